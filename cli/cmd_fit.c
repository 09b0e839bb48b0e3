/* pneudrive fit: identify unknown coefficients from targets or a measured trace (NLopt). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "cli.h"
#include "pneudrive/fit.h"
#include "pneudrive/output.h"

static const char fit_help[] =
    "usage: pneudrive fit CONFIG --free KEY:LO:HI [--free ...] (--targets FILE | --trace FILE.csv\n"
    "                     [--columns time_s,x_m,p1_Pa,...]) [-o FITTED.json] [--json] [options]\n"
    "\n"
    "Identify unknown coefficients: bounded least squares with NLopt BOBYQA from several starts.\n"
    "Targets are cycle features with tolerances (weights), e.g. examples/paper_targets.json:\n"
    "  {\"targets\": [{\"feature\": \"steady.v_mean_m_s\", \"value\": 0.85, \"tol\": 0.05}, ...]}\n"
    "features: <stage>.<field>, stage acceleration|steady|deceleration|positioning|braking, field\n"
    "t_start_s|t_end_s|v_mean_m_s|v_max_m_s|v_min_m_s|p1_end_Pa|p2_end_Pa|p1_mean_Pa|p2_mean_Pa|x_end_m;\n"
    "or final.t_stop_s|final.x_stop_m|final.error_m|final.v_max_m_s|final.positioned|\n"
    "final.error_held_m|final.t_left_band_s|final.x_end_m.\n"
    "A trace is a CSV with a time_s column (as written by pneudrive run -o); the model is resampled\n"
    "at its instants and fitted in least squares over --columns (default: every known column).\n"
    "\n"
    "options:\n"
    "  --free KEY:LO:HI      a free parameter and its bounds; units allowed (valve.supply.d:4 mm:8 mm)\n"
    "  --targets FILE        target features (JSON)\n"
    "  --trace FILE.csv      measured trace\n"
    "  --columns LIST        columns of the trace to fit\n"
    "  -o, --output FILE     write CONFIG edited to the fitted values (only the keys that\n"
    "                        changed, each in its unit; comments and layout kept); -o CONFIG\n"
    "                        edits CONFIG itself in place\n"
    "  --starts N            BOBYQA starts (default 6)\n"
    "  --max-evals N         model evaluations per start (default 300)\n"
    "  --seed S              seed of the start points (default 1)\n"
    "  --units si|engineering  the summary's parameter values in SI or in mm, bar (gauge if\n"
    "                        sim.pressure_reference = gauge), degC, l/min (default sim.units, si)\n"
    "  --json                print the result as JSON instead of text (no progress lines):\n"
    "                        the cost, each --free parameter (unit, bounds, given, value,\n"
    "                        sigma, sensitivity, on_bound), the fitted drive's stop and each\n"
    "                        target's feature (renamed by the set: steady.p1_end_bar), in the\n"
    "                        --units set with a \"units\" block\n"
    "  --set KEY=VALUE       override a parameter of CONFIG first (repeatable)\n"
    "  -q, --quiet           no progress lines\n"
    "\n"
    "example:\n"
    "  pneudrive fit examples/paper.json --targets examples/paper_targets.json \\\n"
    "      --free valve.supply.d:4mm:9mm --free carriage.F_coulomb:0:40 -o out/fitted.json\n";

typedef struct fit_opts {
  const char *targets, *trace, *columns;
  pneu_fit_options fit;
  int units; /* --units: pneu_unit_set of the summary's values */
  int json;  /* --json: the result as JSON on stdout */
} fit_opts;

/* fit's own options (a cli_own_fn). */
static int fit_opt(cli_args *c, int argc, char **argv, int *i, int *missing) {
  fit_opts *o = c->user;
  const char *v;
  if (cli_flag_opt(argv, *i, "--json", &o->json)) return CLI_OK;
  if (cli_str_opt(argc, argv, i, "--targets", &o->targets, missing) ||
      cli_str_opt(argc, argv, i, "--trace", &o->trace, missing) ||
      cli_str_opt(argc, argv, i, "--columns", &o->columns, missing))
    return CLI_OK;
  const int urc = cli_units_opt(argc, argv, i, missing, &o->units);
  if (urc != CLI_NEXT) return urc;
  if (cli_opt(argc, argv, i, "--seed", NULL, &v, missing)) {
    int seed, rc = *missing ? CLI_OK : cli_count_option("--seed", v, 1, 1 << 30, &seed);
    if (!*missing && !rc) o->fit.seed = (unsigned)seed;
    return rc;
  }
  return cli_search_opt(argc, argv, i, missing, &o->fit.starts, &o->fit.max_evals);
}

/* A target's feature in the set: its name renamed by its unit's suffix (p1_end_Pa:
 * p1_end_bar), its value and the model's converted, its tolerance a width (scaled only). */
static void json_target(FILE *f, const cli_units *cu, const pneu_fit_target *tg, double model,
                        int within, int last) {
  char key[96];
  const double zero = cli_shown_key(cu, tg->feature, 0, key, sizeof key),
               scale = cli_shown_key(cu, tg->feature, 1, key, sizeof key) - zero;
  fputs("    {\"feature\": ", f);
  cli_json_str(f, key);
  fputs(", \"model\": ", f);
  cli_json_num(f, cu, cli_shown_key(cu, tg->feature, model, key, sizeof key));
  fputs(", \"value\": ", f);
  cli_json_num(f, cu, cli_shown_key(cu, tg->feature, tg->value, key, sizeof key));
  fputs(", \"tol\": ", f);
  cli_json_num(f, cu, scale * tg->tol);
  fprintf(f, ", \"within\": %s}%s\n", within ? "true" : "false", last ? "" : ",");
}

int cli_fit(int argc, char **argv) {
  pneu_fit_free fr[PNEU_FIT_MAX_FREE];
  fit_opts o = {.fit = pneu_fit_default_options(), .units = -1};
  cli_args a = {.cmd = "fit",
                .help = fit_help,
                .accept = CLI_ARG_QUIET | CLI_ARG_OUTPUT | CLI_ARG_SET | CLI_ARG_FREE,
                .own = fit_opt,
                .user = &o,
                .fr = fr};
  int rc = cli_parse_args(&a, argc, argv);
  if (rc || a.help_shown) return rc;
  pneu_error err;
  if (!a.config || a.nfree == 0 || (!o.targets) == (!o.trace)) {
    cli_error("fit: need CONFIG, at least one --free and exactly one of --targets, --trace "
              "(try pneudrive fit --help)");
    return CLI_USAGE;
  }
  /* before the search; -o CONFIG is allowed (edited in place), not onto the targets or trace */
  const char *ins[2] = {o.targets, o.trace};
  if ((rc = cli_check_outputs("fit", ins, 2, &a.output, 1))) return rc;
  pneu_params p;
  rc = cli_load(&p, a.config, a.sets, a.nsets);
  if (rc || (rc = cli_resolve_free("--free", &p, fr, a.nfree))) return rc;
  pneu_fit_target tg[PNEU_FIT_MAX_TARGETS];
  int ntg = 0;
  pneu_fit_data data = {0};
  if (o.targets && pneu_fit_load_targets(o.targets, tg, PNEU_FIT_MAX_TARGETS, &ntg, &err)) {
    cli_error("%s", err.message);
    return CLI_FAIL;
  }
  if (o.trace && pneu_fit_load_trace(o.trace, o.columns, &data, &err)) {
    cli_error("%s", err.message);
    return CLI_FAIL;
  }
  cli_meter meter;
  const int quiet = a.quiet || o.json;
  cli_meter_start(&meter, "fit: evaluations", quiet);
  cli_progress_state ps = {.quiet = quiet, .best = INFINITY, .fr = fr, .what = "cost",
                           .meter = &meter,
                           .total = (size_t)o.fit.starts * (size_t)o.fit.max_evals};
  pneu_fit_result *res = malloc(sizeof *res);
  if (!res) {
    cli_error("out of memory");
    pneu_fit_data_free(&data);
    return CLI_FAIL;
  }
  if (!quiet)
    printf("pneudrive fit %s: %d free parameters, %s, %d starts x %d evaluations\n", a.config,
           a.nfree, o.targets ? "targets" : "trace", o.fit.starts, o.fit.max_evals);
  const pneu_status fst = pneu_fit(&p, fr, a.nfree, tg, ntg, o.trace ? &data : NULL, &o.fit,
                                   cli_progress, &ps, res, &err);
  cli_meter_clear(&meter);
  if (fst) {
    cli_error("%s", err.message);
    free(res);
    pneu_fit_data_free(&data);
    return CLI_FAIL;
  }
  const int text = !o.json; /* the tables; --json prints the JSON at the end instead */
  if (text) {
    printf("cost %.6g -> %.6g after %d evaluations (%d failed simulations)\n", res->cost0,
           res->cost, res->evals, res->failures);
    printf("%-28s %14s %14s %14s %12s %s\n", "parameter", "initial", "fitted", "1-sigma",
           "sensitivity", "unit");
  }
  char bound[200];
  const cli_units cu = cli_units_of(cli_units_set(o.units, &p), &p);
  for (int j = 0; j < a.nfree && text; ++j) {
    const int on = cli_at_bound(&fr[j], res->x[j], bound, sizeof bound);
    const char *ru = cli_range_unit(&fr[j]), *u;
    const double x0 = cli_shown(&cu, ru, res->x0[j], &u),
                 unit = cli_shown(&cu, ru, 1, NULL) - cli_shown(&cu, ru, 0, NULL); /* a width */
    printf("%-28s %14.6g %14.6g %14s %12s %s%s%s%s\n", fr[j].key, x0,
           cli_shown(&cu, ru, res->x[j], NULL),
           cli_num("%.3g", unit * res->sigma[j], "not pinned"),
           cli_num("%.4g", res->sensitivity[j], "none"), u, on ? "  (" : "", bound,
           on ? ")" : "");
  }
  if (text)
    printf("(initial, fitted and 1-sigma in the unit column; sensitivity: the residuals' change "
           "over each --free range, in tolerances or a trace column's range: a pure number)\n");
  /* The fitted drive must run and give every target's feature (issue 21, row 10): a fit whose
   * best point never reaches a target's stage (a cycle that never comes to rest) or does not
   * simulate has fitted nothing, and says so. A target missed by more than its tolerance is a
   * result ("within NO"), not a failure. */
  char why[6200] = "";
  pneu_sim *sim;
  pneu_trace tr;
  pneu_result r = {0};
  double model[PNEU_FIT_MAX_TARGETS]; /* each target's feature of the fitted cycle, NaN: none */
  int ran = 0;
  pneu_trace_init(&tr);
  if (pneu_sim_create(&sim, &res->fitted, &err) != PNEU_OK) {
    snprintf(why, sizeof why, "the fitted parameters do not simulate: %s", err.message);
  } else {
    if (pneu_sim_run(sim, &tr, &r, &err) != PNEU_OK) {
      snprintf(why, sizeof why, "the fitted drive's run fails: %s", err.message);
    } else {
      const double band = res->fitted.control.accuracy;
      ran = 1;
      if (!text) {
      } else if (r.stopped)
        printf("fitted drive: stops at error %+.3f mm, margin %.3f mm to the band ±%.3g mm "
               "(control.accuracy)%s\n", 1e3 * r.error, 1e3 * (band - fabs(r.error)),
               1e3 * band, fabs(r.error) > band ? ": outside it" : "");
      else
        printf("fitted drive: not at rest by t = %.4f s: no margin to the band ±%.3g mm\n",
               r.t_end, 1e3 * band);
    }
    if (!why[0] && ntg > 0) { /* the fitted cycle against each target */
      if (text) printf("%-28s %12s %12s %12s %8s\n", "target", "model", "article", "tol", "within");
      for (int i = 0; i < ntg; ++i) {
        double v;
        int present;
        pneu_fit_feature(tg[i].feature, &tr, &r, &v, &present);
        present = present && isfinite(v);
        model[i] = present ? v : NAN;
        if (text)
          printf("%-28s %12s %12.5g %12.3g %8s\n", tg[i].feature,
                 cli_num("%.5g", present ? v : NAN, "none"), tg[i].value, tg[i].tol,
                 present && fabs(v - tg[i].value) <= tg[i].tol ? "yes" : "NO");
        if (!present && !why[0])
          snprintf(why, sizeof why, "the fitted drive gives no %s (%s)", tg[i].feature,
                   r.stopped ? "its stage never happens" : "it never comes to rest braked");
      }
    }
    pneu_sim_destroy(sim);
  }
  pneu_trace_free(&tr);
  if (why[0]) {
    cli_error("fit: no feasible fit: %s; the parameters are left as given%s%s", why,
              a.output ? ", nothing written to " : "", a.output ? a.output : "");
    free(res);
    pneu_fit_data_free(&data);
    return CLI_FAIL;
  }
  rc = a.output ? cli_write_params_file(a.config, a.output, &res->fitted, o.json) : CLI_OK;
  if (rc == CLI_OK && o.json) {
    FILE *f = stdout;
    const double band = res->fitted.control.accuracy;
    fputs("{\n  ", f);
    cli_units_json(f, &cu, ",\n  \"config\": ");
    cli_json_str(f, a.config);
    fprintf(f, ",\n  \"data\": ");
    cli_json_str(f, o.targets ? o.targets : o.trace);
    fprintf(f, ", \"kind\": \"%s\",\n  \"cost_given\": %.10g, \"cost\": %.10g, \"evals\": %d, "
               "\"failures\": %d,\n", o.targets ? "targets" : "trace", res->cost0, res->cost,
            res->evals, res->failures);
    cli_json_free(f, &cu, fr, a.nfree, res->x0, res->x, res->sigma, res->sensitivity);
    fprintf(f, "  \"fitted\": {\"stopped\": %s, ", ran && r.stopped ? "true" : "false");
    cli_json_key(f, &cu, "error_m", ran && r.stopped ? r.error : NAN, ", ");
    cli_json_key(f, &cu, "accuracy_m", band, ", ");
    cli_json_key(f, &cu, "margin_to_band_m", ran && r.stopped ? band - fabs(r.error) : NAN, "},\n");
    fputs("  \"targets\": [\n", f);
    for (int i = 0; i < ntg; ++i)
      json_target(f, &cu, &tg[i], model[i], fabs(model[i] - tg[i].value) <= tg[i].tol, i + 1 == ntg);
    fprintf(f, "  ],\n  \"output\": ");
    if (a.output) cli_json_str(f, a.output);
    else fputs("null", f);
    fputs("\n}\n", f);
  }
  free(res);
  pneu_fit_data_free(&data);
  return rc;
}
