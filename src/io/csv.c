/*
 * Trace → CSV (include/pneudrive/io.h): a header of unit-carrying column names, one row per
 * sample, written atomically through pneu_file_write_atomic (src/io/outfile.c: temporary file
 * next to the target, flushed, synced, renamed; nothing partial, nothing clobbered).
 */
#include <errno.h>
#include <stdio.h>
#include <string.h>

#include "pneudrive/io.h"
#include "pneudrive/output.h"

typedef struct csv_job {
  const pneu_trace *tr;
  const char *path;
} csv_job;

static pneu_status write_rows(FILE *f, void *ctx, pneu_error *err) {
  const csv_job *job = ctx;
  const pneu_trace *tr = job->tr;
  const int nc = pneu_trace_ncols(tr); /* the trace's columns: the netlist's */
  for (int c = 0; c < nc; ++c)
    if (fprintf(f, "%s%s", c ? "," : "", pneu_trace_column(tr, c)->name) < 0) goto fail;
  if (fputc('\n', f) == EOF) goto fail;
  for (size_t r = 0; r < tr->rows; ++r) {
    const double *row = pneu_trace_row(tr, r);
    for (int c = 0; c < nc; ++c)
      if (fprintf(f, "%s%.9g", c ? "," : "", row[c]) < 0) goto fail;
    if (fputc('\n', f) == EOF) goto fail;
  }
  if (!ferror(f)) return PNEU_OK;
fail:
  return pneu_error_set(err, PNEU_EIO, "cannot write %s: %s", job->path,
                        strerror(errno ? errno : EIO));
}

pneu_status pneu_trace_write_csv(const pneu_trace *tr, const char *path, pneu_error *err) {
  if (!tr || !path || !*path)
    return pneu_error_set(err, PNEU_EINVAL, "write CSV: no trace or no output path");
  if (tr->rows > 0 && !tr->data)
    return pneu_error_set(err, PNEU_EINVAL, "write CSV %s: trace has %zu rows but no data", path,
                          tr->rows);
  csv_job job = {tr, path};
  return pneu_file_write_atomic(path, write_rows, &job, err);
}
