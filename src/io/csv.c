/*
 * Trace → CSV (include/pneudrive/io.h): a header of unit-carrying column names (in SI, or in
 * the engineering set: x_mm, p1_bar or p1_barg, T1_degC, G1_l_min_ANR; src/io/engunits.c), one
 * row per sample, written atomically through pneu_file_write_atomic (src/io/outfile.c: temporary file
 * next to the target, flushed, synced, renamed; nothing partial, nothing clobbered).
 *
 * Each number is the shortest text that reads back to the same double (pneu_fmt_double,
 * src/io/numfmt.c): a row is formatted into one buffer and written with one fwrite, without
 * printf (which was a third of a whole `run`, docs/performance.md "Fast output").
 */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "io/engunits.h"
#include "io/numfmt.h"
#include "pneudrive/io.h"
#include "pneudrive/output.h"

typedef struct csv_job {
  const pneu_trace *tr;
  const char *path;
  int units, gauge; /* pneu_unit_set; engineering pressures gauge */
  double p_atm;     /* [Pa] the gauge reference */
} csv_job;

static pneu_status write_rows(FILE *f, void *ctx, pneu_error *err) {
  const csv_job *job = ctx;
  const pneu_trace *tr = job->tr;
  const int nc = pneu_trace_ncols(tr); /* the trace's columns: the netlist's */
  double *scale = malloc((size_t)(nc + 1) * 3 * sizeof *scale), *offset = scale + nc + 1,
         *gauge = offset + nc + 1;
  if (!scale) return pneu_error_set(err, PNEU_ENOMEM, "write %s: out of memory", job->path);
  const int patm = job->units == PNEU_UNITS_ENGINEERING && job->gauge;
  for (int c = 0; c < nc; ++c) {
    const char *name = pneu_trace_column(tr, c)->name;
    char eng[PNEU_COLUMN_NAME + 16];
    int g = 0;
    scale[c] = 1, offset[c] = 0;
    if (job->units == PNEU_UNITS_ENGINEERING &&
        pneu_eng_column(name, job->gauge, eng, sizeof eng, &scale[c], &offset[c], &g))
      name = eng;
    gauge[c] = g ? job->p_atm : 0;
    if (fprintf(f, "%s%s", c ? "," : "", name) < 0) goto fail_free;
  }
  if (patm && fprintf(f, "," PNEU_ENG_PATM_COLUMN) < 0) goto fail_free;
  if (fputc('\n', f) == EOF) goto fail_free;
  char patm_text[PNEU_FMT_DOUBLE_MAX + 1];
  patm_text[pneu_fmt_double(job->p_atm * 1e-5, patm_text)] = '\0';
  char *line = malloc((size_t)(nc + 1) * (PNEU_FMT_DOUBLE_MAX + 1) + 1);
  if (!line) {
    free(scale);
    return pneu_error_set(err, PNEU_ENOMEM, "write %s: out of memory", job->path);
  }
  for (size_t r = 0; r < tr->rows; ++r) {
    const double *row = pneu_trace_row(tr, r);
    char *o = line;
    for (int c = 0; c < nc; ++c) {
      o += pneu_fmt_double(job->units == PNEU_UNITS_SI ? row[c]
                                                       : (row[c] - gauge[c]) * scale[c] + offset[c],
                           o);
      *o++ = c + 1 < nc || patm ? ',' : '\n';
    }
    if (patm) {
      const size_t k = strlen(patm_text);
      memcpy(o, patm_text, k);
      o += k;
      *o++ = '\n';
    }
    if (nc == 0 && !patm) *o++ = '\n';
    if (fwrite(line, 1, (size_t)(o - line), f) != (size_t)(o - line)) {
      free(line);
      goto fail_free;
    }
  }
  free(line);
  free(scale);
  if (!ferror(f)) return PNEU_OK;
  goto fail;
fail_free:
  free(scale);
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
  csv_job job = {tr, path, PNEU_UNITS_SI, 0, 0};
  return pneu_file_write_atomic(path, write_rows, &job, err);
}

pneu_status pneu_trace_write_csv_units(const pneu_trace *tr, const char *path, int units,
                                       int gauge, double p_atm, pneu_error *err) {
  if (!tr || !path || !*path)
    return pneu_error_set(err, PNEU_EINVAL, "write CSV: no trace or no output path");
  if (tr->rows > 0 && !tr->data)
    return pneu_error_set(err, PNEU_EINVAL, "write CSV %s: trace has %zu rows but no data", path,
                          tr->rows);
  if (units != PNEU_UNITS_SI && units != PNEU_UNITS_ENGINEERING)
    return pneu_error_set(err, PNEU_EINVAL, "write CSV %s: unknown unit set %d", path, units);
  csv_job job = {tr, path, units, gauge != 0, p_atm};
  return pneu_file_write_atomic(path, write_rows, &job, err);
}
