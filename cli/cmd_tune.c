/* pneudrive tune: switching points for the shortest cycle at the required accuracy, for the
 * nominal drive or (with --disturb) for every disturbed drive of a robustness study. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "pneudrive/fit.h"
#include "pneudrive/output.h"
#include "pneudrive/robust.h"

static const char tune_help[] =
    "usage: pneudrive tune CONFIG --free KEY:LO:HI [--free ...] [--accuracy DL] [-o TUNED.json]\n"
    "                      [--margin M] [--starts N] [--max-evals N] [--set KEY=VALUE]... [-q]\n"
    "                      [--json] [--units si|engineering]\n"
    "                      [--disturb KEY:LO:HI[:normal:MEAN:SIGMA] ... [--quantile Q]\n"
    "                       [--samples N] [--method sobol|lhs|grid|corners] [--seed S] [--jobs J]]\n"
    "\n"
    "Find the shortest cycle that still stops within the required accuracy of the target:\n"
    "minimise the time at rest braked over the free parameters (switching points, throttles)\n"
    "subject to |x_stop - control.x_target| <= DL (NLopt COBYLA, several starts).\n"
    "With --disturb (robust tuning), every evaluation runs the cycle over the same samples of\n"
    "the disturbed drives (as pneudrive robust) and minimises the worst cycle time (or its\n"
    "quantile Q) subject to |error| <= DL on every sample.\n"
    "\n"
    "options:\n"
    "  --free KEY:LO:HI   a tuned parameter and its bounds; units allowed (control.x_slow:250mm:350mm)\n"
    "  --accuracy DL      required positioning accuracy ΔL_max, e.g. \"0.5 mm\" (default 0.5 mm)\n"
    "  --margin M         the tuned stop keeps at least M inside the band ±DL (the search\n"
    "                     holds ±(DL - M)); default 0. The result states the margin it keeps\n"
    "                     and every tuned value that ends on a bound of its --free\n"
    "  -o, --output FILE  write CONFIG edited to the tuned values (only the keys that\n"
    "                     changed, each in its unit; comments and layout kept); -o CONFIG\n"
    "                     edits CONFIG itself in place\n"
    "  --starts N         COBYLA starts (default 4)\n"
    "  --max-evals N      evaluations per start (default 200)\n"
    "  --set KEY=VALUE    override a parameter of CONFIG first (repeatable)\n"
    "  --disturb SPEC     a disturbed parameter, as for pneudrive robust (repeatable)\n"
    "  --quantile Q       minimise that quantile of the cycle time over the samples (0.95: p95;\n"
    "                     default 1, the worst case); the accuracy holds on every sample\n"
    "  --samples N        samples per evaluation (default 64; check the result with a larger\n"
    "                     pneudrive robust study of another seed)\n"
    "  --method M         sobol (default), lhs, grid or corners (the corners alone miss the\n"
    "                     worst errors inside the box on the reference drive)\n"
    "  --seed S           seed of the design (default 1)\n"
    "  --units si|engineering  the summary's parameter values in SI or in mm, bar (gauge if\n"
    "                     sim.pressure_reference = gauge), degC, l/min (default sim.units, si)\n"
    "  --json             print the result as JSON instead of text (no progress lines): the\n"
    "                     cycle before and after, the margin to the band and each --free\n"
    "                     parameter (unit, bounds, given, value, on_bound), in the --units\n"
    "                     set with a \"units\" block (what pneudrive report --with reads)\n"
    "  --jobs J           threads per evaluation (default: one per processor)\n"
    "  -q, --quiet        no progress lines\n"
    "\n"
    "example:\n"
    "  pneudrive tune examples/paper.json --free control.x_slow:250mm:355mm \\\n"
    "      --free control.x_brake:355mm:366mm --accuracy 0.5mm -o out/tuned.json\n"
    "  pneudrive tune examples/paper.json --free control.x_slow:250mm:355mm \\\n"
    "      --free control.x_brake:340mm:366mm --disturb carriage.mass:4kg:9kg \\\n"
    "      --disturb gas.p_supply:5.4bar:6.6bar --disturb carriage.F_ext:0N:60N\n";

typedef struct tune_opts {
  pneu_robust_tune_options rt;
  double margin; /* [m] --margin: kept inside the band ±accuracy */
  pneu_disturbance dist[PNEU_FIT_MAX_FREE];
  int samples_given;
  int units; /* --units: pneu_unit_set of the summary's values */
  int json;  /* --json: the result as JSON on stdout */
} tune_opts;

/* tune's own options (a cli_own_fn); c->user is the tune_opts. */
static int tune_opt(cli_args *c, int argc, char **argv, int *i, int *missing) {
  tune_opts *o = c->user;
  const char *v;
  if (cli_flag_opt(argv, *i, "--json", &o->json)) return CLI_OK;
  int rc = cli_accuracy_opt(argc, argv, i, missing, &o->rt.tune.accuracy);
  if (rc != CLI_NEXT) return rc;
  if ((rc = cli_units_opt(argc, argv, i, missing, &o->units)) != CLI_NEXT) return rc;
  rc = cli_margin_opt(argc, argv, i, missing, &o->margin);
  if (rc != CLI_NEXT) return rc;
  if (cli_opt(argc, argv, i, "--quantile", NULL, &v, missing)) {
    if (*missing) return CLI_OK;
    char *end;
    const double q = strtod(v, &end);
    if (end == v || *end || !(q > 0 && q <= 1)) {
      cli_error("--quantile: \"%s\" is not a number in (0, 1]", v);
      return CLI_FAIL;
    }
    o->rt.quantile = q;
    return CLI_OK;
  }
  if (cli_opt(argc, argv, i, "--samples", NULL, &v, missing)) {
    if (*missing) return CLI_OK;
    int n = 0;
    if (cli_count_option("--samples", v, 1, PNEU_ROBUST_MAX_SAMPLES, &n)) return CLI_FAIL;
    o->rt.samples = (size_t)n;
    o->samples_given = 1;
    return CLI_OK;
  }
  rc = cli_design_opt(argc, argv, i, missing, "tune", o->dist, &o->rt.nd, &o->rt.design, &o->rt.seed);
  if (rc != CLI_NEXT) return rc;
  if (cli_opt(argc, argv, i, "--jobs", NULL, &v, missing))
    return *missing ? CLI_OK : cli_count_option("--jobs", v, 1, 256, &o->rt.jobs);
  return cli_search_opt(argc, argv, i, missing, &o->rt.tune.starts, &o->rt.tune.max_evals);
}

/* A line of the study's summary: the worst and p95 cycle time, the error range, within. */
/* The tuned values beside the given ones, each that ends on a bound of its --free said so, and
 * the margin the stop keeps to the band ±band (|error|: the worst over the samples if robust). */
static void print_values(const pneu_fit_free *fr, int nfree, const pneu_tune_result *res,
                         double band, double margin, const cli_units *cu) {
  char note[200];
  for (int j = 0; j < nfree; ++j) {
    const int on = cli_at_bound(&fr[j], res->x[j], note, sizeof note);
    const char *u;
    const double x0 = cli_shown(cu, cli_range_unit(&fr[j]), res->x0[j], &u);
    printf("  %-28s %12.6g -> %12.6g %s%s%s\n", fr[j].key, x0,
           cli_shown(cu, cli_range_unit(&fr[j]), res->x[j], NULL), u, on ? "  " : "", note);
  }
  printf("  margin to the band ±%.3g mm: %.3f mm (|error| %.3f mm%s)\n", 1e3 * band,
         1e3 * (band - fabs(res->error)), 1e3 * fabs(res->error),
         margin > 0 ? ", --margin demanded" : "; --margin M demands one");
  if (margin > 0) printf("  (--margin %.3g mm: the search held ±%.3g mm)\n", 1e3 * margin,
                         1e3 * (band - margin));
}

/* The result as JSON (--json): what the text gives, in the unit set; robust: over n samples,
 * t_stop the objective (the worst or the quantile), error the worst |error|. */
static void print_json(const cli_args *a, const pneu_fit_free *fr, const pneu_tune_result *res,
                       const tune_opts *o, double band, size_t n, const cli_units *cu) {
  FILE *f = stdout;
  fputs("{\n  ", f);
  cli_units_json(f, cu, ",\n  \"config\": ");
  cli_json_str(f, a->config);
  if (n)
    fprintf(f, ",\n  \"robust\": {\"samples\": %zu, \"design\": \"%s\", \"disturbances\": %d, "
               "\"quantile\": %.10g}", n, pneu_robust_design_name(o->rt.design), o->rt.nd,
            o->rt.quantile);
  fprintf(f, ",\n  \"objective\": \"%s\", \"evals\": %d,\n  ",
          !n ? "t_stop" : o->rt.quantile >= 1 ? "worst t_stop" : "t_stop quantile", res->evals);
  cli_json_key(f, cu, "accuracy_m", band, ", ");
  cli_json_key(f, cu, "margin_demanded_m", o->margin, ",\n  ");
  cli_json_key(f, cu, "t_stop_given_s", res->t_stop0, ", ");
  cli_json_key(f, cu, "t_stop_s", res->t_stop, ",\n  ");
  cli_json_key(f, cu, "error_given_m", res->error0, ", ");
  cli_json_key(f, cu, "error_m", res->error, ", ");
  cli_json_key(f, cu, "margin_to_band_m", band - fabs(res->error), ",\n");
  cli_json_free(f, cu, fr, a->nfree, res->x0, res->x, NULL, NULL);
  fprintf(f, "  \"output\": ");
  if (a->output) cli_json_str(f, a->output);
  else fputs("null", f);
  fputs("\n}\n", f);
}

/* No point of the search holds the accuracy (issue 21, row 8): one line on stderr, exit 1, no
 * output file; robust: the accuracy is to hold on every disturbed cycle. */
static int infeasible(const cli_args *a, double accuracy, int evals, int robust) {
  cli_error("tune: no feasible point: %s %d evaluations %s to rest within +-%.3g mm of the "
            "target; the parameters are left as given%s%s", robust ? "in none of the" : "no cycle of the",
            evals, robust ? "did every disturbed cycle come" : "came", 1e3 * accuracy,
            a->output ? ", nothing written to " : "", a->output ? a->output : "");
  return CLI_FAIL;
}

static void study_line(const char *what, const pneu_sweep_point *pt, size_t n, int nd,
                       double accuracy) {
  pneu_robust_summary s;
  pneu_error err;
  if (pneu_robust_summarise(pt, n, nd, accuracy, &s, &err)) return;
  printf("  %-8s t_stop worst %s, p95 %s, mean %s; error %s to %s; within +-%.3g mm: %zu of "
         "%zu%s\n", what, cli_num("%.4f s", s.t_stop.max, "none"),
         cli_num("%.4f s", s.t_stop.p95, "none"), cli_num("%.4f s", s.t_stop.mean, "none"),
         cli_num("%+.3f mm", 1e3 * s.error.min, "none"),
         cli_num("%+.3f mm", 1e3 * s.error.max, "none"), 1e3 * accuracy, s.within, n,
         s.failed + s.moving ? " (some failed or not at rest)" : "");
}

static int tune_robust(const cli_args *a, const pneu_fit_free *fr, tune_opts *o,
                       const pneu_params *p) {
  o->rt.dist = o->dist;
  for (int j = 0; j < o->rt.nd; ++j)
    for (int k = 0; k < a->nfree; ++k)
      if (strcmp(o->dist[j].range.key, fr[k].key) == 0) {
        cli_error("tune: %s is both tuned and disturbed", fr[k].key);
        return CLI_FAIL;
      }
  const size_t n = pneu_robust_count(o->rt.design, o->rt.nd, o->rt.samples);
  if (n == 0 || n > PNEU_ROBUST_MAX_SAMPLES) {
    cli_error("tune: the %s design gives %zu samples; at most %d per evaluation",
              pneu_robust_design_name(o->rt.design), n, PNEU_ROBUST_MAX_SAMPLES);
    return CLI_FAIL;
  }
  pneu_tune_result *res = malloc(sizeof *res);
  pneu_sweep_point *before = calloc(n, sizeof *before), *after = calloc(n, sizeof *after);
  if (!res || !before || !after) {
    cli_error("out of memory");
    free(res), free(before), free(after);
    return CLI_FAIL;
  }
  cli_meter meter;
  const int quiet = a->quiet || o->json;
  cli_meter_start(&meter, "tune: evaluations", quiet);
  cli_progress_state ps = {.quiet = quiet, .best = INFINITY, .fr = fr,
                           .what = o->rt.quantile >= 1 ? "worst t_stop [s]" : "t_stop quantile [s]",
                           .meter = &meter,
                           .total = (size_t)o->rt.tune.starts * (size_t)o->rt.tune.max_evals};
  if (!quiet)
    printf("pneudrive tune %s: %d parameters over %zu disturbed drives (%s, %d disturbances), "
           "accuracy %.3g mm on every one, objective: %s of t_stop\n", a->config, a->nfree, n,
           pneu_robust_design_name(o->rt.design), o->rt.nd, 1e3 * o->rt.tune.accuracy,
           o->rt.quantile >= 1 ? "the worst" : "a quantile");
  pneu_error err;
  const pneu_status st = pneu_tune_robust(p, fr, a->nfree, &o->rt, cli_progress, &ps, res, before,
                                          after, &err);
  cli_meter_clear(&meter);
  if (st) {
    cli_error("%s", err.message);
    free(res), free(before), free(after);
    return CLI_FAIL;
  }
  const char *given = cli_num("%.4f s", res->t_stop0, "no rest");
  const char *given_e = cli_num("%.3f mm", 1e3 * res->error0, "none");
  int rc;
  const cli_units cu = cli_units_of(o->units, p);
  if (!res->feasible) {
    if (!o->json) {
      printf("objective %s, worst |error| %s as given; no point holds the accuracy on every "
             "sample in %d evaluations of %zu cycles\n", given, given_e, res->evals, n);
      study_line("given:", before, n, o->rt.nd, o->rt.tune.accuracy);
    }
    rc = infeasible(a, o->rt.tune.accuracy, res->evals, 1);
  } else if (o->json) {
    rc = a->output ? cli_write_params_file(a->config, a->output, &res->tuned, 1) : CLI_OK;
    if (rc == CLI_OK) print_json(a, fr, res, o, o->rt.tune.accuracy + o->margin, n, &cu);
  } else {
    printf("objective %s, worst |error| %s  ->  %.4f s, worst |error| %.3f mm  (%d "
           "evaluations of %zu cycles)\n", given, given_e, res->t_stop, 1e3 * res->error,
           res->evals, n);
    print_values(fr, a->nfree, res, o->rt.tune.accuracy + o->margin, o->margin, &cu);
    study_line("given:", before, n, o->rt.nd, o->rt.tune.accuracy);
    study_line("tuned:", after, n, o->rt.nd, o->rt.tune.accuracy);
    rc = a->output ? cli_write_params_file(a->config, a->output, &res->tuned, 0) : CLI_OK;
  }
  free(res), free(before), free(after);
  return rc;
}

int cli_tune(int argc, char **argv) {
  pneu_fit_free fr[PNEU_FIT_MAX_FREE];
  tune_opts o = {.rt = pneu_robust_tune_default_options(), .units = -1};
  cli_args a = {.cmd = "tune",
                .help = tune_help,
                .accept = CLI_ARG_QUIET | CLI_ARG_OUTPUT | CLI_ARG_SET | CLI_ARG_FREE,
                .own = tune_opt,
                .user = &o,
                .fr = fr};
  int rc = cli_parse_args(&a, argc, argv);
  if (rc || a.help_shown) return rc;
  if (!a.config || a.nfree == 0) {
    cli_error("tune: need CONFIG and at least one --free (try pneudrive tune --help)");
    return CLI_USAGE;
  }
  if (!(o.margin < o.rt.tune.accuracy)) {
    cli_error("--margin: %.3g mm leaves no band inside the accuracy ±%.3g mm", 1e3 * o.margin,
              1e3 * o.rt.tune.accuracy);
    return CLI_USAGE;
  }
  o.rt.tune.accuracy -= o.margin; /* the search holds the band less the margin */
  /* before the search; -o CONFIG is allowed: the file edited in place (atomically, after the
   * search, from the file as it was) */
  if ((rc = cli_check_outputs("tune", NULL, 0, &a.output, 1))) return rc;
  pneu_params p;
  rc = cli_load(&p, a.config, a.sets, a.nsets);
  if (!rc) o.units = cli_units_set(o.units, &p);
  if (rc || (rc = cli_resolve_free("--free", &p, fr, a.nfree)) ||
      (rc = cli_resolve_disturb(&p, o.dist, o.rt.nd)))
    return rc;
  if (o.rt.nd > 0) return tune_robust(&a, fr, &o, &p);
  const pneu_tune_options opt = o.rt.tune;
  pneu_error err;
  pneu_tune_result *res = malloc(sizeof *res);
  if (!res) {
    cli_error("out of memory");
    return CLI_FAIL;
  }
  cli_meter meter;
  const int quiet = a.quiet || o.json;
  cli_meter_start(&meter, "tune: evaluations", quiet);
  cli_progress_state ps = {.quiet = quiet, .best = INFINITY, .fr = fr, .what = "t_stop [s]",
                           .meter = &meter,
                           .total = (size_t)opt.starts * (size_t)opt.max_evals};
  if (!quiet)
    printf("pneudrive tune %s: %d parameters, accuracy %.3g mm%s, %d starts x %d evaluations\n",
           a.config, a.nfree, 1e3 * (opt.accuracy + o.margin),
           o.margin > 0 ? " less --margin" : "", opt.starts, opt.max_evals);
  const pneu_status st = pneu_tune(&p, fr, a.nfree, &opt, cli_progress, &ps, res, &err);
  cli_meter_clear(&meter);
  if (st) {
    cli_error("%s", err.message);
    free(res);
    return CLI_FAIL;
  }
  const char *given = cli_num("%.4f s", res->t_stop0, "no rest");
  const char *given_e = cli_num("%+.3f mm", 1e3 * res->error0, "none");
  const cli_units cu = cli_units_of(o.units, &p);
  if (!res->feasible) {
    if (!o.json)
      printf("cycle %s, error %s as given; no feasible point in %d evaluations\n", given,
             given_e, res->evals);
    rc = infeasible(&a, opt.accuracy, res->evals, 0);
  } else if (o.json) {
    rc = a.output ? cli_write_params_file(a.config, a.output, &res->tuned, 1) : CLI_OK;
    if (rc == CLI_OK) print_json(&a, fr, res, &o, opt.accuracy + o.margin, 0, &cu);
  } else {
    printf("cycle %s, error %s  ->  %.4f s, error %+.3f mm  (%d evaluations)\n", given, given_e,
           res->t_stop, 1e3 * res->error, res->evals);
    print_values(fr, a.nfree, res, opt.accuracy + o.margin, o.margin, &cu);
    rc = a.output ? cli_write_params_file(a.config, a.output, &res->tuned, 0) : CLI_OK;
  }
  free(res);
  return rc;
}
