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

static void csv_value(FILE *f, double v, const cli_units *cu) {
  if (cu->set == PNEU_UNITS_SI)
    cli_csv_num(f, v);
  else if (isfinite(v))
    fprintf(f, "%.15g", v); /* converted: more digits, so that it reads back to the SI value */
  fputc(',', f);
}

void cli_csv_param_head(FILE *f, const pneu_fit_free *r, const cli_units *cu) {
  const char *u;
  cli_shown(cu, cli_range_unit(r), 0, &u);
  fprintf(f, "%s[%s],", r->key, u);
}

void cli_csv_param(FILE *f, const pneu_fit_free *r, double si, const cli_units *cu) {
  csv_value(f, cli_shown(cu, cli_range_unit(r), si, NULL), cu);
}

void cli_csv_patm_head(FILE *f, const cli_units *cu) {
  if (cu->gauge) fputs("p_atm[bar],", f);
}

void cli_csv_patm(FILE *f, const cli_units *cu) {
  if (cu->gauge) csv_value(f, 1e-5 * cu->p_atm, cu);
}

void cli_csv_cycle_head(FILE *f, const cli_units *cu) {
  const char *len;
  cli_shown(cu, "m", 0, &len);
  fprintf(f, "t_B_s,t_D_s,t_stop_s,x_stop_%s,error_%s,steps,", len, len);
}

void cli_csv_cycle(FILE *f, const pneu_result *r, const cli_units *cu) {
  const double t[] = {r->t_cmd[PNEU_PHASE_SLOW - 1], r->t_cmd[PNEU_PHASE_BRAKE - 1], r->t_stop};
  cli_csv_nums(f, t, 3);
  csv_value(f, cli_shown(cu, "m", r->x_stop, NULL), cu);
  csv_value(f, cli_shown(cu, "m", r->error, NULL), cu);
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
