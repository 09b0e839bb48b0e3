/*
 * Fuzz target: the CSV trace reader pneu_trace_read_csv (src/io/csvread.c, used by
 * `pneudrive plot`) and, for what it accepts, the writer pneu_trace_write_csv (src/io/csv.c).
 *
 * Input: the bytes of a CSV file. The reader takes a path, so the input is written to one
 * temporary file per process (in /dev/shm when it exists: the writer fsync()s).
 *
 * Properties checked (beyond "no crash, no sanitizer report"):
 *   - a failure has a non-empty one-line message (no control characters) that starts with the
 *     file's path, err.code == status, and leaves the trace empty (no rows, no events);
 *   - a success gives at least one row, every time finite and non-decreasing, events in time
 *     order with phases 1..5 and times that are row times, no infinite value (NaN only in
 *     the columns the file lacks; "nan" and "inf" in the file are refused);
 *   - what was read with every column is written back and read again: same rows and events; a
 *     second write -> read cycle is exact (the writer's %.9g is a fixed point of read -> write).
 */
#define _POSIX_C_SOURCE 200809L

#include <math.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "fuzz.h"
#include "pneudrive/io.h"
#include "pneudrive/output.h"
#include "pneudrive/sim.h"

static char in_path[64], out_path[64];

static void cleanup(void) {
  if (in_path[0]) unlink(in_path);
  if (out_path[0]) unlink(out_path);
}

static void make_paths(void) {
  if (in_path[0]) return;
  struct stat sb;
  const char *dir = stat("/dev/shm", &sb) == 0 && S_ISDIR(sb.st_mode) ? "/dev/shm" : "/tmp";
  snprintf(in_path, sizeof in_path, "%s/pneu_fuzz_trace_%ld.csv", dir, (long)getpid());
  snprintf(out_path, sizeof out_path, "%s/pneu_fuzz_trace_%ld_out.csv", dir, (long)getpid());
  atexit(cleanup);
}

static void check_message(pneu_status st, const pneu_error *err, const char *path) {
  size_t n = strnlen(err->message, sizeof err->message);
  FUZZ_CHECK(n < sizeof err->message, "message not terminated");
  FUZZ_CHECK(n > 0, "empty message for status %d", (int)st);
  FUZZ_CHECK(err->code == st, "err.code %d != status %d: %s", (int)err->code, (int)st,
             err->message);
  for (size_t i = 0; i < n; ++i)
    FUZZ_CHECK((unsigned char)err->message[i] >= 0x20 && err->message[i] != 0x7f,
               "control character 0x%02x at %zu in: %s", (unsigned char)err->message[i], i,
               err->message);
  FUZZ_CHECK(strncmp(err->message, path, strlen(path)) == 0, "message does not name %s: %s",
             path, err->message);
}

static void check_trace(const pneu_trace *tr) {
  FUZZ_CHECK(tr->rows > 0, "success without rows");
  double prev = -INFINITY;
  for (size_t r = 0; r < tr->rows; ++r) {
    double t = pneu_trace_row(tr, r)[PNEU_COL_TIME];
    FUZZ_CHECK(isfinite(t) && t >= prev, "row %zu: time %g after %g", r, t, prev);
    prev = t;
  }
  double tev = -INFINITY;
  for (size_t i = 0; i < tr->nevents; ++i) {
    const pneu_event *e = &tr->events[i];
    FUZZ_CHECK(e->phase >= PNEU_PHASE_ACCEL && e->phase <= PNEU_PHASE_STOPPED,
               "event %zu: phase %d", i, e->phase);
    FUZZ_CHECK(e->t >= tev, "event %zu: time %g before %g", i, e->t, tev);
    FUZZ_CHECK(memchr(e->what, '\0', sizeof e->what) != NULL, "event %zu: text not terminated",
               i);
    int found = 0;
    for (size_t r = 0; r < tr->rows && !found; ++r)
      found = pneu_trace_row(tr, r)[PNEU_COL_TIME] == e->t;
    FUZZ_CHECK(found, "event %zu at t = %g is at no row's time", i, e->t);
    tev = e->t;
  }
}

static int same_value(double a, double b) { return (isnan(a) && isnan(b)) || a == b; }

/* exact: every value identical; else the shapes and event phases only. */
static void check_same(const pneu_trace *a, const pneu_trace *b, int exact, const char *what) {
  FUZZ_CHECK(a->rows == b->rows, "%s: %zu rows, then %zu", what, a->rows, b->rows);
  FUZZ_CHECK(a->nevents == b->nevents, "%s: %zu events, then %zu", what, a->nevents, b->nevents);
  for (size_t i = 0; i < a->nevents; ++i)
    FUZZ_CHECK(a->events[i].phase == b->events[i].phase && a->events[i].kind == b->events[i].kind,
               "%s: event %zu differs", what, i);
  if (!exact) return;
  for (size_t r = 0; r < a->rows; ++r)
    for (int c = 0; c < PNEU_COL_COUNT; ++c)
      FUZZ_CHECK(same_value(pneu_trace_row(a, r)[c], pneu_trace_row(b, r)[c]),
                 "%s: row %zu column %s: %.17g then %.17g", what, r, pneu_column_name(c),
                 pneu_trace_row(a, r)[c], pneu_trace_row(b, r)[c]);
}

/* Write tr to out_path and read it back into back; both must succeed. */
static void write_read(const pneu_trace *tr, pneu_trace *back) {
  pneu_error err;
  pneu_status st = pneu_trace_write_csv(tr, out_path, &err);
  FUZZ_CHECK(st == PNEU_OK, "writing what was read failed: %s", err.message);
  st = pneu_trace_read_csv(back, out_path, &err);
  FUZZ_CHECK(st == PNEU_OK, "reading what was written failed: %s", err.message);
  check_trace(back);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  make_paths();
  FILE *f = fopen(in_path, "wb");
  if (!f) return 0;
  size_t put = size ? fwrite(data, 1, size, f) : 0;
  if (fclose(f) != 0 || put != size) return 0;

  pneu_trace tr, tr2, tr3;
  pneu_trace_init(&tr);
  pneu_trace_init(&tr2);
  pneu_trace_init(&tr3);
  pneu_error err;
  pneu_status st = pneu_trace_read_csv(&tr, in_path, &err);
  if (st != PNEU_OK) {
    check_message(st, &err, in_path);
    FUZZ_CHECK(tr.rows == 0 && tr.nevents == 0, "failed read left %zu rows, %zu events",
               tr.rows, tr.nevents);
  } else {
    check_trace(&tr);
    /* every value the file gave is finite; the columns it lacks are NaN, and a trace with
     * those is not written back (the reader refuses a written "nan") */
    int complete = 1;
    for (size_t r = 0; r < tr.rows; ++r)
      for (int c = 0; c < PNEU_COL_COUNT; ++c) {
        double v = pneu_trace_row(&tr, r)[c];
        FUZZ_CHECK(!isinf(v), "row %zu column %s: %g accepted", r, pneu_column_name(c), v);
        if (isnan(v)) complete = 0;
      }
    if (complete) {
      write_read(&tr, &tr2);
      check_same(&tr, &tr2, 0, "read -> write -> read");
      write_read(&tr2, &tr3);
      check_same(&tr2, &tr3, 1, "second write -> read");
    }
  }
  pneu_trace_free(&tr);
  pneu_trace_free(&tr2);
  pneu_trace_free(&tr3);
  return 0;
}
