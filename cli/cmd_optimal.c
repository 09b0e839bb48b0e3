/* pneudrive optimal: the time-optimal command AFE of Fig. 1 beside the tuned trapezoid ABCDE. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "pneudrive/fit.h"
#include "pneudrive/io.h"
#include "pneudrive/output.h"

static const char optimal_help[] =
    "usage: pneudrive optimal CONFIG [--target X] [--accuracy DL] [--switches N]\n"
    "                         [--method bang|direct] [--json] [--units si|engineering]\n"
    "                         [-o OPT.json] [--write-config FILE] [--plot FILE]\n"
    "                         [--set KEY=VALUE]... [-q]\n"
    "       pneudrive optimal CONFIG --valve-delays A:B:STEP|A,B,... [--switches N] ...\n"
    "\n"
    "The minimum-time bang-bang command AFE of Fig. 1 for the drive of CONFIG with the\n"
    "proportional R2 (control.strategy afe, examples/afe.json): u = +1 from A, the switch F to\n"
    "u = -1, u = 0 and the brake at v = 0. F is found by a bracketed root search on the full\n"
    "model so that the carriage rests inside +-DL of the target (at its near edge, the shortest\n"
    "such cycle); beside it the trapezoid ABCDE of the same drive (on/off R2) tuned for minimum\n"
    "time at the same accuracy (free control.x_slow, control.x_brake and control.x_close).\n"
    "Every cycle must be positioned: at rest with its valves shut, and within +-DL over\n"
    "control.dwell.\n"
    "\n"
    "options:\n"
    "  --target X      target position, e.g. \"363 mm\" (default control.x_target)\n"
    "  --accuracy DL   required accuracy, e.g. \"0.5 mm\" (default 0.5 mm)\n"
    "  --switches N    1 (default): the one-switch AFE; 2..4: also the bang-bang command\n"
    "                  u = +1, -1, +1, ... with N switches and a free brake time, searched\n"
    "                  with NLopt COBYLA on the full model (is one switch optimal?)\n"
    "  --method M      bang (default): the bang-bang commands above; direct: also the\n"
    "                  time-optimal command by a direct method: the spool rate piecewise\n"
    "                  constant on N intervals plus the brake time (control.strategy rate),\n"
    "                  single shooting with NLopt SLSQP on the first rest with its holding\n"
    "                  margin as a constraint, N doubled from the switches (up to 15) until\n"
    "                  the time changes by at most 1 ms (t_ocp_s; starts from the\n"
    "                  --switches N command, without it from the fastest of 2, 3 and 4\n"
    "                  switches, t_multi_tried_s); the costate of\n"
    "                  the solution gives its gradient and switching function (JSON)\n"
    "  --valve-delays L the cycle time of each scheme against the on/off valves' switching\n"
    "                  delay control.valve.delay, L in ms (e.g. 0:20:5): at each delay the\n"
    "                  trapezoid (solenoid and stepper-driven R2), the AFE and with\n"
    "                  --switches N the N-switch command searched again; a table, -o JSON,\n"
    "                  --plot the curves\n"
    "  --json          print the comparison as JSON\n"
    "  -o FILE         write the comparison as JSON (atomically)\n"
    "  --write-config FILE  write CONFIG edited to the AFE command found: control.x_switch\n"
    "                  (and control.strategy, switch_kind, x_target where they differ),\n"
    "                  only the keys that changed, each in its unit, comments and layout\n"
    "                  kept; --write-config CONFIG edits CONFIG itself in place\n"
    "  --units U       si (default: sim.units) or engineering: the table's and the JSON's\n"
    "                  positions in mm (target_mm, x_switch_mm), pressures in bar (gauge,\n"
    "                  p1_max_afe_barg, under sim.pressure_reference = gauge); the JSON\n"
    "                  states them in its \"units\" block\n"
    "  --plot FILE     Fig. 1 from the simulation: the phase plane (speed against position)\n"
    "                  of both trajectories with A, B, C, D, E and F marked, and their\n"
    "                  position, speed and chamber pressures over time (.png, .svg, .pdf);\n"
    "                  with --method direct also FILE_sigma.EXT, the switching function of\n"
    "                  the direct solution from its costate\n"
    "  --plot-size WxH plot size in pixels (PNG, SVG) or points (PDF)\n"
    "  --set KEY=VALUE override a parameter of CONFIG first (repeatable)\n"
    "  -q, --quiet     no table\n";

typedef struct opt_opts {
  pneu_optimal_options o;
  int json;
  double delays[PNEU_DELAY_MAX]; /* [s] --valve-delays */
  int ndelays;
  int units; /* --units: pneu_unit_set, -1 for the file's sim.units */
  const char *write_config; /* --write-config FILE: CONFIG edited to the AFE command */
} opt_opts;

static int length_opt(const char *name, const char *v, double *out) {
  pneu_error err;
  if (pneu_units_convert(v, "m", 0, 101325.0, out, &err)) {
    cli_error("%s: \"%s\" is not a length (e.g. \"0.5 mm\")", name, v);
    return CLI_USAGE;
  }
  return CLI_OK;
}

static int optimal_opt(cli_args *c, int argc, char **argv, int *i, int *missing) {
  opt_opts *o = c->user;
  const char *v;
  if (cli_flag_opt(argv, *i, "--json", &o->json)) return CLI_OK;
  if (cli_str_opt(argc, argv, i, "--write-config", &o->write_config, missing)) return CLI_OK;
  const int urc = cli_units_opt(argc, argv, i, missing, &o->units);
  if (urc != CLI_NEXT) return urc;
  if (cli_opt(argc, argv, i, "--target", NULL, &v, missing))
    return *missing ? CLI_OK : length_opt("--target", v, &o->o.target);
  if (cli_opt(argc, argv, i, "--accuracy", NULL, &v, missing))
    return *missing ? CLI_OK : length_opt("--accuracy", v, &o->o.accuracy);
  if (cli_opt(argc, argv, i, "--method", NULL, &v, missing)) {
    if (*missing) return CLI_OK;
    if (strcmp(v, "bang") == 0) {
      o->o.method = PNEU_OPTIMAL_BANG;
    } else if (strcmp(v, "direct") == 0) {
      o->o.method = PNEU_OPTIMAL_DIRECT;
    } else {
      cli_error("--method: \"%s\": expected bang or direct", v);
      return CLI_USAGE;
    }
    return CLI_OK;
  }
  if (cli_opt(argc, argv, i, "--valve-delays", NULL, &v, missing))
    return *missing ? CLI_OK : cli_parse_delays(v, o->delays, &o->ndelays);
  if (cli_opt(argc, argv, i, "--switches", NULL, &v, missing))
    return *missing ? CLI_OK : cli_count_option("--switches", v, 1, 4, &o->o.switches);
  return CLI_NEXT;
}

typedef struct json_ctx {
  const pneu_optimal_result *r;
  cli_units cu; /* the unit set of the keys named by their SI unit (target_m: target_mm) */
} json_ctx;

/* "key": v with key and v in the unit set (null if not finite). */
static void put_num(FILE *f, const cli_units *cu, const char *si_key, double v, int last) {
  char key[80];
  v = cli_shown_key(cu, si_key, v, key, sizeof key);
  if (isfinite(v))
    fprintf(f, "  \"%s\": %.9g%s\n", key, v, last ? "" : ",");
  else
    fprintf(f, "  \"%s\": null%s\n", key, last ? "" : ",");
}

/* `"key": [v0, v1, ...]` (fmt each value), followed by `tail`. */
static void put_list(FILE *f, const char *key, const double *v, int n, const char *fmt,
                     const char *tail) {
  fprintf(f, "\"%s\": [", key);
  for (int k = 0; k < n; ++k) {
    if (k) fputs(", ", f);
    fprintf(f, fmt, v[k]);
  }
  fprintf(f, "]%s", tail);
}

/* "key": v (null if not finite), then tail. */
static void put_opt(FILE *f, const char *key, double v, const char *tail) {
  if (isfinite(v)) fprintf(f, "\"%s\": %.6g%s", key, v, tail);
  else fprintf(f, "\"%s\": null%s", key, tail);
}

/* The air of one scheme's full cycle: air_cycle_WHO_kg, exhaust_cycle_WHO_kg, energy_cycle_WHO_J. */
static void put_cycle_air(FILE *f, const cli_units *cu, const char *who,
                          const pneu_optimal_cycle *cy) {
  char key[64];
  snprintf(key, sizeof key, "air_cycle_%s_kg", who);
  put_num(f, cu, key, cy->cycle_air_kg, 0);
  snprintf(key, sizeof key, "exhaust_cycle_%s_kg", who);
  put_num(f, cu, key, cy->cycle_exhaust_kg, 0);
  snprintf(key, sizeof key, "energy_cycle_%s_J", who);
  put_num(f, cu, key, cy->cycle_energy_J, 0);
}

static pneu_status write_json(FILE *f, void *ctx, pneu_error *err) {
  const pneu_optimal_result *r = ((json_ctx *)ctx)->r;
  const cli_units *cu = &((json_ctx *)ctx)->cu;
  char sens_key[48];
  const double len = cli_shown_key(cu, "sensitivity_m", 1, sens_key, sizeof sens_key);
  fprintf(f, "{\n  ");
  cli_units_json(f, cu, ",\n");
  put_num(f, cu, "target_m", r->target, 0);
  put_num(f, cu, "accuracy_m", r->accuracy, 0);
  fprintf(f, "  \"switches\": %d,\n", r->switches);
  if (isfinite(r->t_multi_tried[1]) || isfinite(r->t_multi_tried[2])) {
    /* the direct method's default start: each multi-switch search, N = 2, 3, 4 */
    fprintf(f, "  \"t_multi_tried_s\": {");
    for (int k = 1; k < 4; ++k)
      fprintf(f, isfinite(r->t_multi_tried[k]) ? "%s\"%d\": %.9g" : "%s\"%d\": null",
              k > 1 ? ", " : "", k + 1, r->t_multi_tried[k]);
    fprintf(f, "},\n");
  }
  put_num(f, cu, "x_switch_m", r->x_switch, 0);
  put_num(f, cu, "t_switch_s", r->afe.t_switch, 0);
  put_num(f, cu, "t_afe_s", r->afe.t_stop, 0);
  put_num(f, cu, "t_abcde_s", r->abcde.t_stop, 0);
  put_num(f, cu, "error_afe_m", r->afe.error, 0);
  put_num(f, cu, "error_abcde_m", r->abcde.error, 0);
  fprintf(f, "  \"feasible_afe\": %s,\n  \"feasible_abcde\": %s,\n",
          r->afe.feasible ? "true" : "false", r->abcde.feasible ? "true" : "false");
  put_num(f, cu, "v_max_afe_m_s", r->afe.v_max, 0);
  put_num(f, cu, "v_max_abcde_m_s", r->abcde.v_max, 0);
  put_num(f, cu, "p1_max_afe_Pa", r->afe.p1_max, 0);
  put_num(f, cu, "p2_max_afe_Pa", r->afe.p2_max, 0);
  put_num(f, cu, "p1_max_abcde_Pa", r->abcde.p1_max, 0);
  put_num(f, cu, "p2_max_abcde_Pa", r->abcde.p2_max, 0);
  put_num(f, cu, "x_slow_abcde_m", r->abcde.params.control.x_slow, 0);
  put_num(f, cu, "x_brake_abcde_m", r->abcde.params.control.x_brake, 0);
  put_num(f, cu, "x_close_abcde_m", r->abcde.params.control.x_close, 0);
  put_num(f, cu, "error_held_afe_m", r->afe.error_held, 0);
  put_num(f, cu, "error_held_abcde_m", r->abcde.error_held, 0);
  put_num(f, cu, "dwell_s", r->abcde.params.control.dwell, 0);
  put_num(f, cu, "air_afe_kg", r->afe.air_kg, 0);
  put_num(f, cu, "air_abcde_kg", r->abcde.air_kg, 0);
  put_num(f, cu, "air_afe_nl", r->afe.air_nl, 0);
  put_num(f, cu, "energy_afe_J", r->afe.energy_J, 0);
  put_num(f, cu, "energy_abcde_J", r->abcde.energy_J, 0);
  put_num(f, cu, "air_abcde_nl", r->abcde.air_nl, 0);
  put_cycle_air(f, cu, "afe", &r->afe);
  put_cycle_air(f, cu, "abcde", &r->abcde);
  fprintf(f, "  \"%s_per_percent\": {", sens_key);
  for (int k = 0; k < (r->switches > 1 ? 3 : 2); ++k) {
    const pneu_optimal_cycle *cy = k == 2 ? &r->multi : k ? &r->abcde : &r->afe;
    fprintf(f, "%s\"%s\": {", k ? ", " : "", k == 2 ? "multi" : k ? "abcde" : "afe");
    for (int i = 0; i < PNEU_SENS_COUNT; ++i) {
      if (isfinite(cy->sens[i]))
        fprintf(f, "%s\"%s\": %.6g", i ? ", " : "", pneu_sens_name(i), len * cy->sens[i]);
      else
        fprintf(f, "%s\"%s\": null", i ? ", " : "", pneu_sens_name(i));
    }
    fprintf(f, "}");
  }
  fprintf(f, "},\n");
  if (r->switches > 1) {
    const pneu_optimal_cycle *m = &r->multi;
    fprintf(f, "  \"t_switches_s\": [");
    for (int k = 0; k < r->switches; ++k) fprintf(f, "%s%.9g", k ? ", " : "", r->t_switches[k]);
    fprintf(f, "],\n");
    put_num(f, cu, "t_brake_s", r->t_brake, 0);
    put_num(f, cu, "t_multi_s", m->t_stop, 0);
    put_num(f, cu, "error_multi_m", m->error, 0);
    fprintf(f, "  \"feasible_multi\": %s,\n", m->feasible ? "true" : "false");
    put_num(f, cu, "v_max_multi_m_s", m->v_max, 0);
    put_num(f, cu, "p1_max_multi_Pa", m->p1_max, 0);
    put_num(f, cu, "p2_max_multi_Pa", m->p2_max, 0);
    put_num(f, cu, "air_multi_kg", m->air_kg, 0);
    put_num(f, cu, "energy_multi_J", m->energy_J, 0);
    put_cycle_air(f, cu, "multi", m);
    fprintf(f, "  \"one_switch_optimal\": %s,\n", r->one_switch_optimal ? "true" : "false");
    fprintf(f, "  \"evals_multi\": %d,\n", r->multi_evals);
  }
  const pneu_optimal_pmp *pm = &r->pmp;
  if (pm->n > 0) {
    fprintf(f, "  \"maximum_principle\": {\"holds\": %s, \"sign_changes\": %d, "
               "\"violations\": %d, \"needles\": %d, ",
            pm->holds ? "true" : "false", pm->sign_changes, pm->violations, pm->n);
    fprintf(f, "\"t_change_s\": ");
    if (isfinite(pm->t_change)) fprintf(f, "%.6g", pm->t_change); else fprintf(f, "null");
    fprintf(f, ", \"eps_s\": %.6g, \"mu_s_per_m\": %.6g,\n    \"s_s\": [", pm->eps, pm->mu);
    for (int k = 0; k < pm->n; ++k) fprintf(f, "%s%.6g", k ? ", " : "", pm->s[k]);
    fprintf(f, "],\n    \"sigma\": [");
    for (int k = 0; k < pm->n; ++k) fprintf(f, "%s%.6g", k ? ", " : "", pm->sigma[k]);
    fprintf(f, "]},\n");
  } else {
    fprintf(f, "  \"maximum_principle\": null,\n");
  }
  const pneu_optimal_direct *d = &r->direct;
  if (d->levels > 0) {
    const pneu_optimal_cycle *cy = &r->direct_cycle;
    fprintf(f, "  \"direct\": {\"feasible\": %s, \"converged\": %s, \"n\": %d, ",
            d->feasible ? "true" : "false", d->converged ? "true" : "false", d->n);
    fprintf(f, "\"t0_s\": %.9g, \"t_grid_s\": %.9g, \"t_brake_s\": %.9g,\n    ",
            d->t0, d->t_grid, d->t_brake);
    put_list(f, "rate", d->rate, d->n, "%.9g", ",\n    ");
    put_list(f, "h_s", d->h, d->n, "%.9g", ",\n    ");
    fprintf(f, "\"levels\": [");
    for (int k = 0; k < d->levels; ++k)
      fprintf(f, "%s{\"n\": %d, \"t_s\": %.9g, \"cycles\": %d}", k ? ", " : "", d->level_n[k],
              isfinite(d->level_t[k]) ? d->level_t[k] : -1.0, d->level_cycles[k]);
    fprintf(f, "],\n    \"start\": \"%s\", \"t_second_start_s\": ", d->start_multi ? "multi" : "afe");
    if (isfinite(d->t_second)) fprintf(f, "%.9g", d->t_second); else fprintf(f, "null");
    fprintf(f, ", \"second_start_better\": %s, \"cycles_second_start\": %d,\n",
            d->second_better ? "true" : "false", d->second_cycles);
    fputs("    ", f);
    put_list(f, "gradient_forward", d->grad_fd, d->grad_n, "%.6g", ",\n    ");
    put_list(f, "gradient_central", d->grad_cd, d->grad_n, "%.6g", ",\n    ");
    fprintf(f, "\"gradient_rel_error\": ");
    if (isfinite(d->grad_err)) fprintf(f, "%.6g", d->grad_err); else fprintf(f, "null");
    fputs(",\n    ", f);
    put_list(f, "gradient_costate", d->grad_adj, d->grad_n, "%.6g", ",\n    ");
    put_list(f, "margin_gradient_central", d->grad_cd_margin, d->grad_n, "%.6g", ",\n    ");
    put_list(f, "margin_gradient_costate", d->grad_adj_margin, d->grad_n, "%.6g", ",\n    ");
    put_opt(f, "gradient_costate_rel_error", d->adj_err, ", ");
    put_opt(f, "margin_gradient_costate_rel_error", d->adj_err_margin, ", ");
    put_opt(f, "holding_margin_N", d->margin, "");
    fprintf(f, ",\n    \"mu_s_per_m\": %.6g, \"mu_margin_s_per_N\": %.6g, \"sigma_dt_s\": %.6g, "
               "\"sigma_agree\": %d, \"sigma_violate\": %d,\n    ",
            d->mu, d->mu_margin, d->sigma_eps, d->sigma_agree, d->sigma_violate);
    put_list(f, "sigma_t_s", d->sigma_t, d->sigma_n, "%.6g", ",\n    ");
    put_list(f, "sigma", d->sigma, d->sigma_n, "%.6g", ",\n    ");
    put_list(f, "sigma_rate", d->sigma_rate, d->sigma_n, "%.6g", ",\n    ");
    fprintf(f, "\"cycles_check\": %d, \"cycles\": %d},\n", d->check_cycles, d->cycles);
    put_num(f, cu, "t_ocp_s", d->feasible ? d->t : NAN, 0);
    put_num(f, cu, "error_ocp_m", cy->error, 0);
    put_num(f, cu, "error_held_ocp_m", cy->error_held, 0);
    fprintf(f, "  \"feasible_ocp\": %s,\n", d->feasible && cy->feasible ? "true" : "false");
    put_num(f, cu, "v_max_ocp_m_s", cy->v_max, 0);
    put_num(f, cu, "air_ocp_kg", cy->air_kg, 0);
    put_num(f, cu, "energy_ocp_J", cy->energy_J, 0);
    fprintf(f, "  \"evals_direct\": %d,\n", d->cycles);
  }
  fprintf(f, "  \"cycles\": %d,\n", r->cycles);
  fprintf(f, "  \"evals_afe\": %d,\n", r->evals);
  fprintf(f, "  \"evals_abcde\": %d\n}\n", r->abcde_evals);
  if (ferror(f)) return pneu_error_set(err, PNEU_EIO, "writing the JSON failed");
  return PNEU_OK;
}

/* Fig. 1: the traces of the trapezoid (trajectory 1), the one-switch AFE (2) and, with more
 * switches, that command, in one phase-plane figure. */
static int plot_fig1(const pneu_optimal_result *r, const char *config, const char *path,
                     const char *size, int quiet, const cli_units *cu) {
  pneu_plot_options opt;
  if (cli_plot_check(path, size, &opt)) return CLI_FAIL;
  opt.units = cu->set, opt.gauge = cu->gauge, opt.p_atm = cu->p_atm; /* (d)'s pressure axis */
  /* the direct method runs with the multi-switch search (switches >= 2): the fourth */
  const int direct = r->direct.feasible && r->switches > 1;
  const pneu_optimal_cycle *cy[4] = {&r->abcde, &r->afe, &r->multi, &r->direct_cycle};
  const int n = (r->switches > 1 ? 3 : 2) + direct;
  pneu_trace tr[4];
  pneu_plot_trajectory tj[4];
  char label[4][160], title[512];
  int rc = CLI_OK;
  for (int k = 0; k < n; ++k) pneu_trace_init(&tr[k]);
  for (int k = 0; k < n && rc == CLI_OK; ++k) {
    pneu_sim *sim = NULL;
    pneu_result res;
    pneu_error err;
    if (pneu_sim_create(&sim, &cy[k]->params, &err) || pneu_sim_run(sim, &tr[k], &res, &err)) {
      cli_error("optimal: --plot: %s", err.message);
      rc = CLI_FAIL;
    }
    pneu_sim_destroy(sim);
    if (k == 0)
      snprintf(label[k], sizeof label[k], "1 ABCDE, tuned trapezoid: %.3f s", cy[k]->t_stop);
    else if (k == 1)
      snprintf(label[k], sizeof label[k], "2 AFE, one switch F: %.3f s", cy[k]->t_stop);
    else if (cy[k] == &r->direct_cycle)
      snprintf(label[k], sizeof label[k], "%d direct, N = %d: %.4f s", k + 1,
               r->direct.n, cy[k]->t_stop);
    else
      snprintf(label[k], sizeof label[k], "3 %d switches + brake time: %.4f s", r->switches,
               cy[k]->t_stop);
    tj[k] = (pneu_plot_trajectory){&tr[k], label[k]};
  }
  if (rc == CLI_OK) {
    snprintf(title, sizeof title, "%s: Fig. 1, trajectories to X = %.1f mm (±%.2f mm)",
             cli_file_name(config),
             1e3 * r->target, 1e3 * r->accuracy);
    opt.title = title;
    pneu_error err;
    if (pneu_plot_phase(tj, n, r->target, r->accuracy, path, &opt, &err)) {
      cli_error("%s", err.message);
      rc = CLI_FAIL;
    } else if (!quiet) {
      cli_out_note("  wrote %s (plot)", path);
    }
  }
  for (int k = 0; k < n; ++k) pneu_trace_free(&tr[k]);
  return rc;
}

/* name with "_sigma" before its extension into out (size n); 0 if it does not fit. */
static int sigma_name(const char *name, char *out, size_t n) {
  const char *dot = strrchr(name, '.'), *slash = strrchr(name, '/');
  if (!dot || (slash && dot < slash)) dot = name + strlen(name);
  const int len = snprintf(out, n, "%.*s_sigma%s", (int)(dot - name), name, dot);
  return len >= 0 && (size_t)len < n;
}

/* The direct method's switching function beside Fig. 1: FIG_sigma.EXT (its text boxes, if
 * asked for, beside Fig. 1's: LABELS_sigma.tsv). */
static int plot_sigma(const pneu_optimal_result *r, const char *fig1, const char *size,
                      int quiet) {
  char path[4096], labels[4096];
  if (!sigma_name(fig1, path, sizeof path)) {
    cli_error("optimal: --plot: %s: name too long", fig1);
    return CLI_FAIL;
  }
  pneu_plot_options opt;
  if (cli_plot_check(path, size, &opt)) return CLI_FAIL;
  if (opt.labels) {
    if (!sigma_name(opt.labels, labels, sizeof labels)) {
      cli_error("optimal: PNEUDRIVE_PLOT_LABELS %s: name too long", opt.labels);
      return CLI_FAIL;
    }
    opt.labels = labels;
  }
  char title[160];
  snprintf(title, sizeof title, "direct method, N = %d: t_ocp = %.6f s; the costate's switching "
           "function", r->direct.n, r->direct.t);
  opt.title = title;
  pneu_error err;
  if (pneu_plot_switching(&r->direct, path, &opt, &err)) {
    cli_error("%s", err.message);
    return CLI_FAIL;
  }
  if (!quiet) cli_out_note("  wrote %s (plot)", path);
  return CLI_OK;
}

int cli_optimal(int argc, char **argv) {
  opt_opts o = {.o = pneu_optimal_default_options(), .units = -1};
  cli_args a = {.cmd = "optimal",
                .help = optimal_help,
                .accept = CLI_ARG_QUIET | CLI_ARG_OUTPUT | CLI_ARG_SET | CLI_ARG_PLOT,
                .own = optimal_opt,
                .user = &o};
  int rc = cli_parse_args(&a, argc, argv);
  if (rc || a.help_shown) return rc;
  if (!a.config) {
    cli_error("optimal: need CONFIG (try pneudrive optimal --help)");
    return CLI_USAGE;
  }
  const char *outs[3] = {a.output, a.plot, o.write_config};
  /* --write-config may be CONFIG (edited in place); -o and --plot may not */
  if ((rc = cli_check_plot(&a)) || (rc = cli_check_outputs("optimal", &a.config, 1, outs, 2)) ||
      (rc = cli_check_outputs("optimal", NULL, 0, outs, 3)))
    return rc;
  if (o.write_config && o.ndelays > 0) {
    cli_error("optimal: --write-config writes the AFE command of one study, not of --valve-delays");
    return CLI_USAGE;
  }
  pneu_params p;
  rc = cli_load(&p, a.config, a.sets, a.nsets);
  if (rc) return rc;
  const cli_units cu = cli_units_of(cli_units_set(o.units, &p), &p);
  if (o.ndelays > 0) return cli_optimal_delays(&p, &o.o, o.delays, o.ndelays, &a, o.json, &cu);
  pneu_optimal_result *r = malloc(sizeof *r);
  if (!r) {
    cli_error("out of memory");
    return CLI_FAIL;
  }
  pneu_error err;
  if (pneu_optimal(&p, &o.o, r, &err)) {
    cli_error("%s", err.message);
    free(r);
    return CLI_FAIL;
  }
  json_ctx jc = {r, cu};
  if (o.json) {
    (void)write_json(stdout, &jc, &err);
  } else if (!a.quiet) {
    const char *len, *pa;
    const double target = cli_shown(&cu, "m", r->target, &len);
    cli_shown(&cu, "Pa", 0, &pa);
    const int eng = cu.set == PNEU_UNITS_ENGINEERING;
    printf("pneudrive optimal %s: target %.*f %s, accuracy +-%.3f mm, %d switch%s%s%s\n",
           a.config, eng ? 1 : 4, target, len, 1e3 * r->accuracy, r->switches,
           r->switches > 1 ? "es" : "", eng ? "; units " : "", eng ? cli_units_text(&cu) : "");
    char p1_label[24], p2_label[24];
    snprintf(p1_label, sizeof p1_label, "peak p1 [%s]", eng ? pa : "bar");
    snprintf(p2_label, sizeof p2_label, "peak p2 [%s]", eng ? pa : "bar");
    printf("                     AFE (bang-bang)   ABCDE (tuned trapezoid)\n");
    printf("  cycle time [s]     %12s      %12s\n", cli_num("%.4f", r->afe.t_stop, "no rest"),
           cli_num("%.4f", r->abcde.t_stop, "no rest"));
    printf("  final error [mm]   %12s      %12s\n", cli_num("%+.3f", 1e3 * r->afe.error, "none"),
           cli_num("%+.3f", 1e3 * r->abcde.error, "none"));
    printf("  within accuracy    %12s      %12s\n", r->afe.feasible ? "yes" : "NO",
           r->abcde.feasible ? "yes" : "NO");
    /* the pressures in bar: absolute, or in engineering units gauge as the set says */
    const cli_units bar = {PNEU_UNITS_ENGINEERING, eng && cu.gauge, cu.p_atm};
    const struct {
      const char *label, *fmt;
      double scale, afe, abcde;
    } rows[] = {{"peak speed [m/s]", "%.3f", 1, r->afe.v_max, r->abcde.v_max},
                {p1_label, "%.3f", 1, cli_shown(&bar, "Pa", r->afe.p1_max, NULL),
                 cli_shown(&bar, "Pa", r->abcde.p1_max, NULL)},
                {p2_label, "%.3f", 1, cli_shown(&bar, "Pa", r->afe.p2_max, NULL),
                 cli_shown(&bar, "Pa", r->abcde.p2_max, NULL)},
                {"air used [g]", "%.3f", 1e3, r->afe.air_kg, r->abcde.air_kg},
                {"air used [l ANR]", "%.3f", 1, r->afe.air_nl, r->abcde.air_nl},
                {"air's energy [J]", "%.1f", 1, r->afe.energy_J, r->abcde.energy_J},
                {"air/cycle [g]", "%.3f", 1e3, r->afe.cycle_air_kg, r->abcde.cycle_air_kg},
                {"air/cycle [l ANR]", "%.3f", 1, r->afe.cycle_air_nl, r->abcde.cycle_air_nl},
                {"energy/cycle [J]", "%.1f", 1, r->afe.cycle_energy_J,
                 r->abcde.cycle_energy_J}};
    for (size_t i = 0; i < sizeof rows / sizeof rows[0]; ++i)
      printf("  %-18s %12s      %12s\n", rows[i].label,
             cli_num(rows[i].fmt, rows[i].scale * rows[i].afe, "none"),
             cli_num(rows[i].fmt, rows[i].scale * rows[i].abcde, "none"));
    for (int i = 0; i < PNEU_SENS_COUNT; ++i)
      printf("  error +1%% %-8s %12s      %12s  [mm]\n", pneu_sens_name(i),
             cli_num("%+.3f", 1e3 * r->afe.sens[i], "none"),
             cli_num("%+.3f", 1e3 * r->abcde.sens[i], "none"));
    printf("  worst over dwell   %12s      %12s  [mm] (%.2f s)\n",
           cli_num("%+.3f", 1e3 * r->afe.error_held, "none"),
           cli_num("%+.3f", 1e3 * r->abcde.error_held, "none"), r->abcde.params.control.dwell);
    const int dx = eng ? 1 : 4; /* 0.1 mm either way */
    printf("  switch             F at %.*f %s (t %s); B at %.*f %s, D at %.*f %s, C at %.*f %s\n",
           dx, cli_shown(&cu, "m", r->x_switch, NULL), len,
           cli_num("%.4f s", r->afe.t_switch, "never"), dx,
           cli_shown(&cu, "m", r->abcde.params.control.x_slow, NULL), len, dx,
           cli_shown(&cu, "m", r->abcde.params.control.x_brake, NULL), len, dx,
           cli_shown(&cu, "m", r->abcde.params.control.x_close, NULL), len);
    const pneu_optimal_pmp *pm = &r->pmp;
    if (pm->n > 0)
      printf("  maximum principle (%d needles of %.0f ms): switching function changes sign %d "
             "time%s, first at %.4f s (F at %.4f s), %d needle%s lower J: %s\n",
             pm->n, 1e3 * pm->eps, pm->sign_changes, pm->sign_changes == 1 ? "" : "s",
             pm->t_change, r->afe.t_switch, pm->violations, pm->violations == 1 ? "" : "s",
             pm->holds ? "holds" : "FAILS");
    else
      printf("  maximum principle: not checked (the one-switch solution could not be varied)\n");
    if (r->switches > 1) {
      const pneu_optimal_cycle *m = &r->multi;
      printf("  %d switches (NLopt, %d runs): cycle %.4f s, error %+.3f mm%s, air %.3f g "
             "(%.3f g per full cycle);\n    u = +1", r->switches, r->multi_evals, m->t_stop,
             1e3 * m->error, m->feasible ? "" : " (NOT within accuracy)", 1e3 * m->air_kg,
             1e3 * m->cycle_air_kg);
      for (int k = 0; k < r->switches; ++k)
        printf(", %+d at %.4f s", k % 2 ? 1 : -1, r->t_switches[k]);
      printf(", brake at %.4f s or v = 0\n", r->t_brake);
      printf("    %s\n", r->one_switch_optimal
                              ? "one switch is optimal: no command with more switches is faster "
                                "by more than 1 ms"
                              : "more switches are faster than the one-switch AFE");
      if (isfinite(r->t_multi_tried[1]) || isfinite(r->t_multi_tried[2])) {
        printf("    the direct method's start, the fastest searched:");
        for (int k = 1; k < 4; ++k) {
          if (isfinite(r->t_multi_tried[k]))
            printf(" %d switches %.7f s;", k + 1, r->t_multi_tried[k]);
          else
            printf(" %d switches not positioned;", k + 1);
        }
        printf("\n");
      }
    }
    const pneu_optimal_direct *d = &r->direct;
    if (d->levels > 0 && d->feasible) {
      printf("  direct method (spool rate on N = %d intervals, SLSQP, %d runs): t_ocp %.6f s, "
             "error %+.3f mm%s;\n    s = +1 to %.4f s", d->n, d->cycles, d->t,
             1e3 * r->direct_cycle.error, r->direct_cycle.feasible ? "" : " (NOT within accuracy)",
             d->t0);
      double t = d->t0;
      for (int k = 0; k < d->n; ++k) {
        printf(", %+.3f for %.2f ms", d->rate[k], 1e3 * d->h[k]);
        t += d->h[k];
      }
      printf(", brake at %.4f s\n", t);
      printf("    levels:");
      for (int k = 0; k < d->levels; ++k) printf(" N = %d %.6f s;", d->level_n[k], d->level_t[k]);
      printf(" %s; second start %s s; gradient vs central differences %.2g\n",
             d->converged ? "converged within 1 ms" : "NOT converged within 1 ms",
             cli_num("%.6f", d->t_second, "infeasible"), d->grad_err);
      printf("    costate: gradient vs central differences %s, holding margin %s N; switching "
             "function: %d points with s = -sign σ, %d against\n",
             cli_num("%.2g", d->adj_err, "none"), cli_num("%.3g", d->margin, "none"),
             d->sigma_agree, d->sigma_violate);
    } else if (d->levels > 0) {
      printf("  direct method: no positioned command found (%d runs)\n", d->cycles);
    }
  }
  /* a trajectory that does not come to rest within the accuracy is no answer (issue 21): one
   * line, exit 1, no output file */
  if (!r->afe.feasible || !r->abcde.feasible) {
    const pneu_optimal_cycle *bad = !r->afe.feasible ? &r->afe : &r->abcde;
    cli_error("optimal: no feasible %s: it %s, outside +-%.3g mm of the target %.4f m%s",
              !r->afe.feasible ? "bang-bang command AFE" : "tuned trapezoid ABCDE",
              cli_num("rests %+.3f mm off", 1e3 * bad->error, "never comes to rest braked"),
              1e3 * r->accuracy, r->target,
              a.output || a.plot || o.write_config ? "; nothing written" : "");
    free(r);
    return CLI_FAIL;
  }
  rc = CLI_OK;
  if (a.output || a.plot) {
    cli_out_begin(); /* both outputs or none */
    if (a.output && pneu_file_write_atomic(a.output, write_json, &jc, &err)) {
      cli_error("%s", err.message);
      rc = CLI_FAIL;
    }
    if (rc == CLI_OK && a.plot) rc = plot_fig1(r, a.config, a.plot, a.plot_size, a.quiet, &cu);
    if (rc == CLI_OK && a.plot && r->direct.feasible)
      rc = plot_sigma(r, a.plot, a.plot_size, a.quiet);
    rc = cli_out_end(rc);
  }
  /* after the other outputs: it may replace CONFIG, which the plot's title names only */
  if (rc == CLI_OK && o.write_config)
    rc = cli_write_params_file(a.config, o.write_config, &r->afe.params, o.json);
  free(r);
  return rc;
}
