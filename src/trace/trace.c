/* Trace columns (PNEU_COLUMN_MAP in include/pneudrive/trace.h) and growable trace arrays. */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "pneudrive/trace.h"

static const struct {
  const char *name, *unit, *desc;
} columns[PNEU_COL_COUNT] = {
#define PNEU_COLUMN_ROW_(id, name, unit, desc) {name, unit, desc},
    PNEU_COLUMN_MAP(PNEU_COLUMN_ROW_)
#undef PNEU_COLUMN_ROW_
};

const char *pneu_column_name(int column) {
  return column >= 0 && column < PNEU_COL_COUNT ? columns[column].name : NULL;
}

const char *pneu_column_unit(int column) {
  return column >= 0 && column < PNEU_COL_COUNT ? columns[column].unit : NULL;
}

const char *pneu_column_desc(int column) {
  return column >= 0 && column < PNEU_COL_COUNT ? columns[column].desc : NULL;
}

int pneu_column_find(const char *name) {
  if (!name) return -1;
  for (int i = 0; i < PNEU_COL_COUNT; ++i)
    if (strcmp(columns[i].name, name) == 0) return i;
  return -1;
}

void pneu_trace_init(pneu_trace *tr) {
  if (tr) memset(tr, 0, sizeof *tr);
}

void pneu_trace_clear(pneu_trace *tr) {
  if (tr) {
    tr->rows = 0;
    tr->nevents = 0;
  }
}

void pneu_trace_free(pneu_trace *tr) {
  if (!tr) return;
  free(tr->data);
  free(tr->events);
  pneu_trace_init(tr);
}

/* Grow *buf (of *cap elements of size elem) to hold at least need elements. */
static pneu_status grow(void **buf, size_t *cap, size_t need, size_t elem, size_t first) {
  if (need <= *cap) return PNEU_OK;
  size_t n = *cap ? *cap : first;
  while (n < need) {
    if (n > SIZE_MAX / 2) return PNEU_ENOMEM;
    n *= 2;
  }
  if (n > SIZE_MAX / elem) return PNEU_ENOMEM;
  void *p = realloc(*buf, n * elem);
  if (!p) return PNEU_ENOMEM;
  *buf = p;
  *cap = n;
  return PNEU_OK;
}

pneu_status pneu_trace_push(pneu_trace *tr, const double *row) {
  if (!tr || !row) return PNEU_EINVAL;
  void *buf = tr->data;
  pneu_status st = grow(&buf, &tr->cap, tr->rows + 1, sizeof(double) * PNEU_COL_COUNT, 256);
  tr->data = buf;
  if (st != PNEU_OK) return st;
  memcpy(tr->data + tr->rows * (size_t)PNEU_COL_COUNT, row, sizeof(double) * PNEU_COL_COUNT);
  tr->rows++;
  return PNEU_OK;
}

pneu_status pneu_trace_push_event(pneu_trace *tr, const pneu_event *ev) {
  if (!tr || !ev) return PNEU_EINVAL;
  void *buf = tr->events;
  pneu_status st = grow(&buf, &tr->evcap, tr->nevents + 1, sizeof(pneu_event), 16);
  tr->events = buf;
  if (st != PNEU_OK) return st;
  tr->events[tr->nevents++] = *ev;
  return PNEU_OK;
}
