/* pneudrive run: simulate one positioning cycle. */
#define _POSIX_C_SOURCE 200809L
#include <sys/stat.h>
#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "pneudrive/output.h"

static const char run_help[] =
    "usage: pneudrive run CONFIG [options]\n"
    "\n"
    "Simulate one positioning cycle of the drive described by CONFIG (JSON) and print a summary.\n"
    "Values in CONFIG may carry units (\"40 mm\", \"6 bar\", \"5 bar gauge\"); pressures are\n"
    "absolute. Every output file is written atomically (temporary file + rename).\n"
    "\n"
    "options:\n"
    "  -o, --output FILE       write the trace: FILE.csv (one row per output instant and per\n"
    "                          event) or FILE.mat (MATLAB v5: columns, units, events, params)\n"
    "  --format csv|mat        format of -o (default: from the extension, .mat else csv)\n"
    "  --units si|engineering  units of every output: the summary, -o (CSV, MAT), --plot's\n"
    "                          axes and --report-json (default sim.units, si); engineering:\n"
    "                          mm, bar (gauge if sim.pressure_reference = gauge), degC,\n"
    "                          l/min ANR;\n"
    "                          stated in the summary's first line, the CSV header, the MAT\n"
    "                          file's units and unit_set, the JSON's \"units\" block\n"
    "  --keep-partial          if the solver fails, keep the trace up to the failure in\n"
    "                          FILE.partial.csv (.mat), FILE being -o's without extension;\n"
    "                          -o's file itself is never written by a failed run\n"
    "  --plot FILE             draw the cycle like the article's Fig. 6: FILE.png (1600x1200),\n"
    "                          FILE.svg or FILE.pdf (A4 landscape)\n"
    "  --plot-size WxH         plot size in pixels (PNG, SVG) or points (PDF)\n"
    "  --report                print the five-stage report (acceleration, steady, deceleration,\n"
    "                          positioning, braking: times, speeds, pressures, positions)\n"
    "  --report-json FILE      write the five-stage report, final position and solver\n"
    "                          statistics as JSON\n"
    "  --set KEY=VALUE         override a parameter, e.g. --set cylinder.bore=\"40 mm\"\n"
    "                          (repeatable)\n"
    "  --t-end S               end of the simulated interval [s]\n"
    "  --dt-out S              output interval [s]\n"
    "  --solver bdf|rk45       CVODE BDF (default) or ARKODE Dormand-Prince 5(4)\n"
    "  --rtol R                relative tolerance\n"
    "  --atol A                absolute tolerance, fraction of each state's scale (default:\n"
    "                          equal to --rtol when that is given, else the configuration's)\n"
    "  -q, --quiet             no summary\n"
    "  -h, --help              this help\n"
    "\n"
    "exit status: 0 success, 1 input, simulation or output error, 2 usage error, 3 not\n"
    "stopped by the end of the run (the outputs are written; give a longer --t-end); a failed\n"
    "run writes no file (but the --keep-partial one) and leaves existing files as they were\n"
    "\n"
    "examples:\n"
    "  pneudrive run examples/paper.json -o out/paper.csv --set control.x_slow=\"300 mm\"\n"
    "  pneudrive run examples/paper.json --plot out/paper.png --report\n"
    "  pneudrive run examples/paper.json -o out/paper.mat --report-json out/report.json\n";

typedef struct run_opts {
  cli_args a; /* CONFIG, -o, --plot, --plot-size, --report, --set, -q */
  const char *format, *report_json;
  const char *rtol; /* --rtol's value, for atol (see parse) */
  int keep_partial;
  int units; /* --units: pneu_unit_set */
} run_opts;

/* Options that are short for --set KEY=VALUE; a repeated one overrides the earlier one. */
enum { SLOT_RTOL = 2, SLOT_ATOL = 3 }; /* their places in as_set */
static const struct {
  const char *option, *key;
} as_set[] = {{"--t-end", "sim.t_end"}, {"--dt-out", "sim.dt_out"}, {"--rtol", "sim.rtol"},
              {"--atol", "sim.atol"},   {"--solver", "sim.solver"}};

/* run's own options (a cli_own_fn). */
static int run_opt(cli_args *c, int argc, char **argv, int *i, int *missing) {
  run_opts *o = c->user;
  const char *v;
  if (cli_flag_opt(argv, *i, "--keep-partial", &o->keep_partial)) return CLI_OK;
  if (cli_str_opt(argc, argv, i, "--report-json", &o->report_json, missing)) return CLI_OK;
  int rc = cli_units_opt(argc, argv, i, missing, &o->units);
  if (rc != CLI_NEXT) return rc;
  if (cli_opt(argc, argv, i, "--format", NULL, &v, missing)) {
    if (*missing) return CLI_OK;
    if (strcmp(v, "csv") != 0 && strcmp(v, "mat") != 0) {
      cli_error("--format: \"%s\" is not one of csv|mat", v);
      return CLI_USAGE;
    }
    o->format = v;
    return CLI_OK;
  }
  for (int s = 0; s < (int)(sizeof as_set / sizeof as_set[0]); ++s)
    if (cli_opt(argc, argv, i, as_set[s].option, NULL, &v, missing)) {
      if (*missing) return CLI_OK;
      if (strcmp(as_set[s].key, "sim.solver") == 0 &&
          strcmp(v, "bdf") != 0 && strcmp(v, "rk45") != 0) {
        cli_error("--solver: \"%s\" is not one of bdf|rk45", v);
        return CLI_USAGE;
      }
      if (s == SLOT_RTOL) o->rtol = v;
      c->slot_flag[s] = as_set[s].option; /* an error names the option given */
      return cli_set_slot(c, s, as_set[s].key, v);
    }
  return CLI_NEXT;
}

static int parse(int argc, char **argv, run_opts *o) {
  int rc = cli_parse_args(&o->a, argc, argv);
  if (rc || o->a.help_shown) return rc;
  const cli_args *a = &o->a;
  if (!a->config) {
    cli_error("run: missing CONFIG (try pneudrive run --help)");
    return CLI_USAGE;
  }
  if (o->format && !a->output) {
    cli_error("run: --format needs -o FILE");
    return CLI_USAGE;
  }
  if (o->keep_partial && !a->output) {
    cli_error("run: --keep-partial needs -o FILE");
    return CLI_USAGE;
  }
  /* A tolerance option gives a result converged to it: --rtol alone sets atol (a fraction of
   * each state's scale) to the same value, as bench does, unless atol is given (--atol, or
   * --set sim.atol=...); the configuration's sim.atol is then overridden. Left at 1e-6, atol
   * limited the accuracy: D moved by 2.4 µs between --rtol 1e-8 and 1e-10. */
  int atol_set = (a->slots_used >> SLOT_ATOL) & 1u;
  for (int k = 0; k < a->nsets && !atol_set; ++k)
    atol_set = strncmp(a->sets[k], "sim.atol=", 9) == 0;
  if (o->rtol && !atol_set) {
    o->a.slot_flag[SLOT_ATOL] = "--rtol (for sim.atol)";
    if ((rc = cli_set_slot(&o->a, SLOT_ATOL, "sim.atol", o->rtol))) return rc;
  }
  return cli_check_plot(a);
}

/* -o FILE: MAT if --format mat, or no --format and FILE ends in .mat (any case). */
static int output_is_mat(const run_opts *o) {
  if (o->format) return strcmp(o->format, "mat") == 0;
  const char *out = o->a.output;
  size_t n = strlen(out);
  return n >= 4 && out[n - 4] == '.' && tolower((unsigned char)out[n - 3]) == 'm' &&
         tolower((unsigned char)out[n - 2]) == 'a' && tolower((unsigned char)out[n - 1]) == 't';
}

/* 1 if the 4-character extension ext equals lower-case want, ignoring ASCII case. */
static int ext_is(const char *ext, const char *want) {
  for (int i = 0; i < 4; ++i)
    if (tolower((unsigned char)ext[i]) != want[i]) return 0;
  return 1;
}

/* FILE.partial.EXT for -o FILE.EXT (EXT: csv or mat, any case), else FILE.partial. */
static int partial_path(const char *out, char *buf, size_t size) {
  const char *dot = strrchr(out, '.'), *slash = strrchr(out, '/');
  size_t stem = strlen(out);
  if (dot && (!slash || dot > slash + 1) && strlen(dot) == 4 &&
      (ext_is(dot, ".csv") || ext_is(dot, ".mat")))
    stem = (size_t)(dot - out);
  int n = snprintf(buf, size, "%.*s.partial%s", (int)stem, out, out + stem);
  return n > 0 && (size_t)n < size;
}

static void summary(const pneu_params *p, const pneu_trace *tr, const pneu_result *r,
                    const char *config, int units) {
  static const char *levels[] = {"program", "circuit"};
  /* positions in m (%.5f) or mm (%.2f): the same digits */
  const cli_units cu = cli_units_of(units, p);
  const char *m;
  const double k = cli_shown(&cu, "m", 1.0, &m);
  const int d = units == PNEU_UNITS_ENGINEERING ? 2 : 5;
  printf("pneudrive run %s: %s level, %s, rtol %g, units %s\n", config, levels[p->control.level],
         pneu_solver_name((pneu_solver)p->sim.solver), p->sim.rtol, cli_units_text(&cu));
  for (size_t i = 0; i < tr->nevents; ++i) {
    const pneu_event *e = &tr->events[i];
    if (e->kind != PNEU_EVENT_COMMAND && e->kind != PNEU_EVENT_BRAKE &&
        e->kind != PNEU_EVENT_STOPPED)
      continue;
    printf("  t = %8.4f s   x = %8.*f %s   v = %7.4f m/s   %s\n", e->t, d, k * e->x, m, e->v,
           e->what);
  }
  if (r->stopped)
    printf("  stopped at t = %.4f s, x = %.*f %s (target %.*f %s, error %+.2f mm)\n", r->t_stop,
           d, k * r->x_stop, m, d, k * r->x_target, m, 1e3 * r->error);
  else
    printf("  not stopped by t = %.4f s: x = %.*f %s (target %.*f %s); give a longer --t-end\n",
           r->t_end, d, k * r->x_stop, m, d, k * r->x_target, m);
  if (r->stopped && r->positioned)
    printf("  positioned: within ±%.2f mm to t = %.4f s (dwell %.3f s), worst %+.3f mm\n",
           1e3 * p->control.accuracy, r->t_end, r->t_end - r->t_stop, 1e3 * r->error_held);
  else if (r->stopped && !r->valves_final)
    printf("  NOT positioned: the supply is still open at the stop (C at control.x_close = "
           "%.*f %s not reached); worst %+.3f mm over the dwell to t = %.4f s%s\n",
           d, k * p->control.x_close, m, 1e3 * r->error_held, r->t_end,
           isnan(r->t_left_band) ? "" : ", out of the band");
  else if (r->stopped)
    printf("  NOT positioned: left ±%.2f mm at t = %.4f s; worst %+.3f mm, x = %.*f %s at "
           "t = %.4f s\n",
           1e3 * p->control.accuracy, r->t_left_band, 1e3 * r->error_held, d, k * r->x_end, m,
           r->t_end);
  printf("  peak speed %.3f m/s\n", r->v_max);
  if (isfinite(r->air_kg))
    printf("  air: %.3f g forward stroke and dwell, %.3f g per full cycle (return stroke %.3f g, "
           "exhaust %.3f g)\n",
           1e3 * r->air_kg, 1e3 * r->cycle_air_kg, 1e3 * r->return_air_kg,
           1e3 * r->cycle_exhaust_kg);
  printf("  solver: %ld steps, %ld RHS evaluations, %ld Jacobians, %ld events\n", r->stats.steps,
         r->stats.rhs_evals, r->stats.jac_evals, r->stats.events);
}

int cli_run(int argc, char **argv) {
  run_opts o = {.a = {.cmd = "run",
                      .help = run_help,
                      .accept = CLI_ARG_QUIET | CLI_ARG_OUTPUT | CLI_ARG_SET | CLI_ARG_PLOT |
                                CLI_ARG_REPORT,
                      .own = run_opt},
                .units = -1};
  o.a.user = &o;
  int rc = parse(argc, argv, &o);
  if (rc || o.a.help_shown) return rc;
  pneu_params p;
  if ((rc = cli_load_args(&p, &o.a))) return rc;
  o.units = cli_units_set(o.units, &p);
  char partial[4096];
  if (o.keep_partial && !partial_path(o.a.output, partial, sizeof partial)) {
    cli_error("%s: path too long", o.a.output);
    return CLI_FAIL;
  }
  const char *outs[4] = {o.a.output, o.a.plot, o.report_json, o.keep_partial ? partial : NULL};
  if ((rc = cli_check_outputs("run", &o.a.config, 1, outs, 4))) return rc;
  pneu_error err;
  pneu_sim *sim;
  if (pneu_sim_create(&sim, &p, &err)) {
    cli_error("%s: %s", o.a.config, err.message);
    return CLI_FAIL;
  }
  pneu_trace tr;
  pneu_trace_init(&tr);
  pneu_result res;
  rc = CLI_OK;
  cli_out_begin(); /* every output below is committed at the end, all or none */
  if (pneu_sim_run(sim, &tr, &res, &err)) {
    rc = CLI_FAIL;
    if (o.keep_partial && err.code == PNEU_ESOLVER && tr.rows > 0) {
      /* the partial file is complete or absent, and the failure is one line either way */
      pneu_error werr;
      int mat = output_is_mat(&o);
      if ((mat ? cli_trace_write_mat(&tr, &p, partial, o.units, &werr)
               : pneu_trace_write_csv(&tr, partial, &werr)) ||
          pneu_output_commit(&werr)) {
        cli_error("%s: %s; the partial trace was not kept: %s", o.a.config, err.message,
                  werr.message);
      } else {
        cli_error("%s: %s", o.a.config, err.message);
        if (!o.a.quiet)
          printf("kept the trace up to the failure (t = %.9g s, %zu rows) in %s\n",
                 pneu_trace_row(&tr, tr.rows - 1)[PNEU_COL_TIME], tr.rows, partial);
      }
    } else {
      cli_error("%s: %s", o.a.config, err.message);
    }
  } else {
    if (!o.a.quiet) summary(&p, &tr, &res, o.a.config, o.units);
    if (o.a.output) {
      int mat = output_is_mat(&o);
      pneu_status st = mat ? cli_trace_write_mat(&tr, &p, o.a.output, o.units, &err)
                           : pneu_trace_write_csv_units(&tr, o.a.output, o.units,
                                                        p.sim.pressure_reference == 1,
                                                        p.gas.p_atm, &err);
      if (st) {
        cli_error("%s", err.message);
        rc = CLI_FAIL;
      } else if (!o.a.quiet) {
        cli_out_note("  wrote %s (%zu rows%s)", o.a.output, tr.rows,
                     mat ? (o.units == PNEU_UNITS_ENGINEERING
                                ? ", MAT v5, engineering units: see its units and unit_set"
                                : ", MAT v5, SI")
                         : o.units == PNEU_UNITS_ENGINEERING ? ", engineering units: see its header"
                                                             : "");
      }
    }
    pneu_report rep;
    int have_rep = 0;
    if (rc == CLI_OK && (o.a.plot || o.a.report || o.report_json)) {
      if (pneu_report_analyse(&tr, NULL, &rep, &err)) {
        cli_error("%s: %s", o.a.config, err.message);
        rc = CLI_FAIL;
      } else {
        have_rep = 1;
      }
    }
    if (have_rep && o.a.plot) {
      char title[512];
      snprintf(title, sizeof title, "pneudrive run %s", cli_file_name(o.a.config));
      const cli_units cu = cli_units_of(o.units, &p);
      if (cli_plot_write(&tr, &rep, o.a.plot, o.a.plot_size, title, o.a.quiet, &cu)) rc = CLI_FAIL;
    }
    if (rc == CLI_OK && have_rep && o.report_json) {
      if (pneu_report_write_json_units(&rep, &res, o.report_json, o.units,
                                       p.sim.pressure_reference == 1, p.gas.p_atm, &err)) {
        cli_error("%s", err.message);
        rc = CLI_FAIL;
      } else if (!o.a.quiet) {
        cli_out_note("  wrote %s (five-stage report)", o.report_json);
      }
    }
    if (rc == CLI_OK && have_rep && o.a.report) {
      const cli_units cu = cli_units_of(o.units, &p); /* gauge only in an engineering set */
      cli_print_report(&rep, &res, &cu);
    }
  }
  rc = cli_out_end(rc);
  if (rc == CLI_OK && !res.stopped) { /* a cycle cut short: the outputs stand, the status says */
    cli_error("%s: not stopped by t = %.4f s (x = %.5f m, target %.5f m): the cycle needs a "
              "longer --t-end than %g s (or sim.t_end); exit status %d",
              o.a.config, res.t_end, res.x_stop, res.x_target, p.sim.t_end, CLI_NOT_STOPPED);
    rc = CLI_NOT_STOPPED;
  }
  pneu_trace_free(&tr);
  pneu_sim_destroy(sim);
  return rc;
}
