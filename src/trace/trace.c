/* Trace columns (PNEU_COLUMN_MAP in include/pneudrive/trace.h), the column tables of traces
 * and growable trace arrays. */
#include <ctype.h>
#include <stdint.h>
#include <stdio.h>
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

/* How the standard columns are plotted (Fig. 6): legend, panel, right axis, scale, colour. */
#define NOPLOT_ "", PNEU_PANEL_NONE, 0, 1.0, -1
#define PLOT_TIME NOPLOT_
#define PLOT_X "x position (left)", PNEU_PANEL_MOTION, 0, 1e3, 0
#define PLOT_V "v speed (right)", PNEU_PANEL_MOTION, 1, 1.0, 1
#define PLOT_A NOPLOT_
#define PLOT_P1 "P₁ chamber 1", PNEU_PANEL_PRESSURE, 0, 1e-5, 0
#define PLOT_P2 "P₂ chamber 2", PNEU_PANEL_PRESSURE, 0, 1e-5, 1
#define PLOT_P3 "P₃ nozzle 1", PNEU_PANEL_PRESSURE, 0, 1e-5, 2
#define PLOT_P4 "P₄ nozzle 2", PNEU_PANEL_PRESSURE, 0, 1e-5, 3
#define PLOT_P5 "P₅ brake", PNEU_PANEL_PRESSURE, 0, 1e-5, 4
#define PLOT_PY NOPLOT_
#define PLOT_T1 "T₁ chamber 1", PNEU_PANEL_TEMPERATURE, 0, 1.0, 0
#define PLOT_T2 "T₂ chamber 2", PNEU_PANEL_TEMPERATURE, 0, 1.0, 1
#define PLOT_FBRAKE "F brake (right)", PNEU_PANEL_SPOOL, 1, 1.0, 1
#define PLOT_FFRIC NOPLOT_
#define PLOT_XS1 "spool 1 (left)", PNEU_PANEL_SPOOL, 0, 1e3, 0
#define PLOT_XS2 "spool 2 (left)", PNEU_PANEL_SPOOL, 0, 1e3, 2
#define PLOT_XS3 "spool 3 (left)", PNEU_PANEL_SPOOL, 0, 1e3, 3
#define PLOT_XS4 "spool 4 (left)", PNEU_PANEL_SPOOL, 0, 1e3, 4
#define PLOT_XT NOPLOT_
#define PLOT_G1 NOPLOT_
#define PLOT_G2 NOPLOT_
#define PLOT_STAGE NOPLOT_
#define PLOT_MODE NOPLOT_

static const pneu_column_info std_info[PNEU_COL_COUNT] = {
#define PNEU_COLUMN_INFO_(id, name, unit, desc) {name, unit, desc, PLOT_##id},
    PNEU_COLUMN_MAP(PNEU_COLUMN_INFO_)
#undef PNEU_COLUMN_INFO_
};

static void copy(char *dst, size_t size, const char *src) { snprintf(dst, size, "%s", src); }

const pneu_column_info *pneu_column_std(int c) {
  return c >= 0 && c < PNEU_COL_COUNT ? &std_info[c] : NULL;
}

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

int pneu_column_derive(const char *name, pneu_column_info *out) {
  if (!name || pneu_column_find(name) >= 0) return 0;
  const size_t n = strlen(name);
  const int pressure = name[0] == 'p' && n > 4 && strcmp(name + n - 3, "_Pa") == 0;
  const int temperature = name[0] == 'T' && n > 3 && strcmp(name + n - 2, "_K") == 0;
  if ((!pressure && !temperature) || n >= PNEU_COLUMN_NAME) return 0;
  const size_t idn = n - 1 - (pressure ? 3 : 2); /* the id between the letter and the unit */
  if (idn == 0) return 0;
  for (size_t i = 1; i <= idn; ++i) {
    const unsigned char ch = (unsigned char)name[i];
    if (!isalnum(ch) && ch != '_' && ch != '.') return 0;
  }
  char id[PNEU_COLUMN_NAME];
  memcpy(id, name + 1, idn);
  id[idn] = '\0';
  memset(out, 0, sizeof *out);
  copy(out->name, sizeof out->name, name);
  copy(out->unit, sizeof out->unit, pressure ? "Pa" : "K");
  snprintf(out->desc, sizeof out->desc, "chamber %.47s %s", id,
           pressure ? "pressure (absolute)" : "temperature");
  snprintf(out->label, sizeof out->label, "%s %.40s", pressure ? "P" : "T", id);
  out->panel = pressure ? PNEU_PANEL_PRESSURE : PNEU_PANEL_TEMPERATURE;
  out->scale = pressure ? 1e-5 : 1.0;
  out->color = -1;
  return 1;
}

pneu_status pneu_trace_set_columns(pneu_trace *tr, const pneu_column_info *cols, int n) {
  if (!tr || !cols || n < PNEU_COL_COUNT || n > PNEU_COL_MAX) return PNEU_EINVAL;
  for (int c = 0; c < PNEU_COL_COUNT; ++c)
    if (strcmp(cols[c].name, columns[c].name) != 0) return PNEU_EINVAL;
  for (int c = 0; c < n; ++c) /* names are terminated and unique */
    if (!memchr(cols[c].name, '\0', sizeof cols[c].name) || !cols[c].name[0]) return PNEU_EINVAL;
  for (int c = PNEU_COL_COUNT; c < n; ++c)
    for (int d = 0; d < c; ++d)
      if (strcmp(cols[c].name, cols[d].name) == 0) return PNEU_EINVAL;
  pneu_column_info *copy_of = malloc((size_t)n * sizeof *copy_of);
  if (!copy_of) return PNEU_ENOMEM;
  memcpy(copy_of, cols, (size_t)n * sizeof *copy_of);
  if (n != pneu_trace_ncols(tr)) { /* rows of another width: start over */
    free(tr->data);
    tr->data = NULL;
    tr->rows = tr->cap = 0;
  }
  free(tr->cols);
  tr->cols = copy_of;
  tr->ncols = n;
  return PNEU_OK;
}

const pneu_column_info *pneu_trace_column(const pneu_trace *tr, int c) {
  if (!tr || c < 0 || c >= pneu_trace_ncols(tr)) return NULL;
  return tr->cols ? &tr->cols[c] : pneu_column_std(c);
}

int pneu_trace_column_find(const pneu_trace *tr, const char *name) {
  if (!tr || !name) return -1;
  for (int c = 0; c < pneu_trace_ncols(tr); ++c)
    if (strcmp(pneu_trace_column(tr, c)->name, name) == 0) return c;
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
  free(tr->cols);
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
  const size_t w = (size_t)pneu_trace_ncols(tr);
  pneu_status st = grow(&buf, &tr->cap, tr->rows + 1, sizeof(double) * w, 256);
  tr->data = buf;
  if (st != PNEU_OK) return st;
  memcpy(tr->data + tr->rows * w, row, sizeof(double) * w);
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
