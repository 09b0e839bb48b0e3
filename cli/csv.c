/* The CSV rows of the studies (robust's samples, sweep's points): the fields their writers share
 * and the file's writing (cli.h). */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "cli.h"
#include "pneudrive/output.h"

void cli_csv_num(FILE *f, double v) {
  if (isfinite(v)) fprintf(f, "%.10g", v);
}

void cli_csv_nums(FILE *f, const double *v, int n) {
  for (int k = 0; k < n; ++k) {
    cli_csv_num(f, v[k]);
    fputc(',', f);
  }
}

void cli_csv_text(FILE *f, const char *s) {
  fputc('"', f);
  for (; *s; ++s) {
    if (*s == '"') fputc('"', f);
    fputc(*s, f);
  }
  fputc('"', f);
}

const char *cli_range_unit(const pneu_fit_free *r) {
  const pneu_param_info *in = r->unit[0] ? NULL : pneu_param_find(r->key);
  return in ? in->unit : r->unit;
}

void cli_csv_param_head(FILE *f, const pneu_fit_free *r) {
  fprintf(f, "%s[%s],", r->key, cli_range_unit(r));
}

void cli_csv_cycle(FILE *f, const pneu_result *r) {
  const double v[] = {r->t_cmd[PNEU_PHASE_SLOW - 1], r->t_cmd[PNEU_PHASE_BRAKE - 1], r->t_stop,
                      r->x_stop, r->error};
  cli_csv_nums(f, v, (int)(sizeof v / sizeof v[0]));
  fprintf(f, "%ld,", r->stats.steps);
}

pneu_status cli_stream_status(FILE *f, const char *path, pneu_error *err) {
  if (!ferror(f)) return PNEU_OK;
  return pneu_error_set(err, PNEU_EIO, "cannot write %s: %s", path, strerror(errno ? errno : EIO));
}

int cli_write_rows(const char *path, pneu_file_writer writer, void *ctx, size_t rows, int quiet) {
  pneu_error err;
  if (pneu_file_write_atomic(path, writer, ctx, &err)) {
    cli_error("%s", err.message);
    return CLI_FAIL;
  }
  if (!quiet) cli_out_note("  wrote %s (%zu rows)", path, rows);
  return CLI_OK;
}
