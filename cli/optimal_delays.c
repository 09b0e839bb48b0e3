/* pneudrive optimal --valve-delays: the cycle time of each scheme against the on/off valves'
 * switching delay (pneu_optimal_delays), as a table, JSON and a plot. */
#include "cli.h"
#include "pneudrive/fit.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "pneudrive/output.h"
#include "pneudrive/study_plot.h"

static int bad_list(const char *v) {
  cli_error("--valve-delays: \"%s\" is not a list of delays in ms: expected A:B:STEP or A,B,C "
            "within 0 to 100 ms, at most %d",
            v, PNEU_DELAY_MAX);
  return CLI_USAGE;
}

static int number(const char **s, double *x) {
  char *end;
  errno = 0;
  *x = strtod(*s, &end);
  if (end == *s || errno || !isfinite(*x) || *x < 0 || *x > 100) return 0;
  *s = end;
  return 1;
}

int cli_parse_delays(const char *v, double *out, int *n) {
  const char *s = v;
  double a, b, step;
  *n = 0;
  if (strchr(v, ':')) {
    if (!number(&s, &a) || *s++ != ':' || !number(&s, &b) || *s++ != ':' || !number(&s, &step) ||
        *s || !(step > 0) || b < a)
      return bad_list(v);
    const double m = floor((b - a) / step + 1e-9) + 1;
    if (m > PNEU_DELAY_MAX) return bad_list(v);
    for (int k = 0; k < (int)m; ++k) out[(*n)++] = 1e-3 * (a + k * step);
    return CLI_OK;
  }
  for (;;) {
    if (*n >= PNEU_DELAY_MAX || !number(&s, &a)) return bad_list(v);
    out[(*n)++] = 1e-3 * a;
    if (!*s) return CLI_OK;
    if (*s++ != ',') return bad_list(v);
  }
}

typedef struct delay_json {
  const pneu_delay_point *pt;
  int n, schemes;
  const cli_units *cu;
} delay_json;

static pneu_status write_json(FILE *f, void *ctx, pneu_error *err) {
  (void)err;
  const delay_json *j = ctx;
  fprintf(f, "{\n  ");
  cli_units_json(f, j->cu, ",\n"); /* every value is a time, in s in both sets */
  fprintf(f, "  \"valve_delay_s\": [");
  for (int k = 0; k < j->n; ++k) fprintf(f, "%s%.9g", k ? ", " : "", j->pt[k].delay);
  fprintf(f, "],\n");
  for (int s = 0; s < j->schemes; ++s) {
    fprintf(f, "  \"t_%s_s\": [", pneu_delay_scheme_name(s));
    for (int k = 0; k < j->n; ++k)
      if (j->pt[k].feasible[s])
        fprintf(f, "%s%.9g", k ? ", " : "", j->pt[k].t[s]);
      else
        fprintf(f, "%snull", k ? ", " : "");
    fprintf(f, "]%s\n", s + 1 < j->schemes ? "," : "");
  }
  fprintf(f, "}\n");
  return PNEU_OK;
}

int cli_optimal_delays(const pneu_params *p, const pneu_optimal_options *o, const double *delay,
                       int n, const cli_args *a, int json, const cli_units *cu) {
  pneu_delay_point *pt = calloc((size_t)n, sizeof *pt);
  if (!pt) {
    cli_error("out of memory");
    return CLI_FAIL;
  }
  pneu_error err;
  if (pneu_optimal_delays(p, o, delay, n, pt, &err)) {
    cli_error("%s", err.message);
    free(pt);
    return CLI_FAIL;
  }
  const int schemes = o->switches > 1 ? PNEU_DELAY_SCHEMES : PNEU_DELAY_MULTI;
  delay_json j = {pt, n, schemes, cu};
  if (json) {
    (void)write_json(stdout, &j, &err);
  } else if (!a->quiet) {
    printf("pneudrive optimal %s --valve-delays: cycle time at rest [s], every cycle positioned "
           "(control.valve.tau %.3g ms)\n", a->config, 1e3 * p->control.valve.tau);
    printf("  delay [ms]  ABCDE on/off R2  ABCDE stepper R2      AFE (1 switch)");
    if (schemes > PNEU_DELAY_MULTI) printf("  %d switches", o->switches);
    printf("\n");
    for (int k = 0; k < n; ++k) {
      printf("  %10.2f", 1e3 * pt[k].delay);
      for (int s = 0; s < schemes; ++s)
        printf("  %16s", cli_num("%.4f", pt[k].feasible[s] ? pt[k].t[s] : NAN, "infeasible"));
      printf("\n");
    }
  }
  int rc = CLI_OK;
  if (a->output || a->plot) {
    cli_out_begin();
    if (a->output && pneu_file_write_atomic(a->output, write_json, &j, &err)) {
      cli_error("%s", err.message);
      rc = CLI_FAIL;
    }
    if (rc == CLI_OK && a->plot) {
      pneu_plot_options opt;
      char title[512];
      if (cli_plot_check(a->plot, a->plot_size, &opt)) {
        rc = CLI_FAIL;
      } else {
        snprintf(title, sizeof title, "%s: cycle time against the valve delay, X = %.1f mm ± %.2f mm", a->config, 1e3 * (isnan(o->target) ?
                 p->control.x_target : o->target), 1e3 * o->accuracy);
        opt.title = title;
        if (pneu_plot_delays(pt, n, schemes > PNEU_DELAY_MULTI, a->plot, &opt, &err)) {
          cli_error("%s", err.message);
          rc = CLI_FAIL;
        } else if (!a->quiet) {
          cli_out_note("  wrote %s (plot)", a->plot);
        }
      }
    }
    rc = cli_out_end(rc);
  }
  free(pt);
  return rc;
}
