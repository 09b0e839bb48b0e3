/* pneudrive plot: draw a trace CSV as a Fig. 6-style figure; helpers shared with run (--plot,
 * --report). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"

static const char plot_help[] =
    "usage: pneudrive plot RESULT.csv --plot FILE [options]\n"
    "\n"
    "Draw a trace written by `pneudrive run -o RESULT.csv` like the article's Fig. 6: four\n"
    "panels on one time axis, (a) carriage position [mm] and speed [m/s], (b) pressures P1-P5\n"
    "[bar, absolute] and those of a netlist's further chambers (columns p<name>_Pa), (c)\n"
    "temperatures T1, T2 [K] (and T<name>_K), (d) spool displacements [mm] and braking\n"
    "force [N] (the braking force alone at the program level, which has no spools). The five\n"
    "stages (acceleration, steady, deceleration, positioning, braking) are recovered from the\n"
    "trace's stage column and drawn as dashed lines on every panel, named above the top one\n"
    "with the commands' letters (A start, B slow down, C closed, D brake, E at rest). When the\n"
    "motion from B to rest takes less than a fifth of the time axis (a long stroke), each\n"
    "panel gets a zoom on it to its right (its window shaded in the whole-axis view).\n"
    "The file is written atomically (temporary file + rename).\n"
    "\n"
    "options:\n"
    "  --plot FILE        FILE.png (default 1600x1200 px), FILE.svg or FILE.pdf (A4 landscape)\n"
    "  --plot-size WxH    size in pixels (PNG, SVG) or points (PDF)\n"
    "  --title TEXT       figure title (default: the CSV's file name)\n"
    "  --report           also print the five-stage report of the trace\n"
    "  --phase            draw the article's Fig. 1 instead: the phase plane (speed against\n"
    "                     position) with the commands marked (A, B, C, D, E; F for a\n"
    "                     bang-bang switch: chamber 2 fed from the supply after it) and the\n"
    "                     position, speed and chamber pressures over time\n"
    "  --with OTHER.csv   one more trace in the same figure (up to 3): on Fig. 6 its curves\n"
    "                     dashed over the first's (long dashes, dash-dot for the next), a\n"
    "                     line under the title naming them; with --phase on Fig. 1\n"
    "  --target X         --phase: the target position, drawn as a line (e.g. \"363 mm\")\n"
    "  --accuracy DL      --phase: and its band +-DL (e.g. \"0.5 mm\")\n"
    "  --units U          si (default) or engineering: Fig. 6's pressure axis in bar absolute\n"
    "                     either way, the temperature axis in K (si) or degC (engineering);\n"
    "                     a CSV holds no gauge reference, so pressures stay absolute here\n"
    "                     (run --units engineering --plot draws them gauge under\n"
    "                     sim.pressure_reference = gauge); a CSV in either set is read\n"
    "  --max-rows N       read at most N rows of each CSV (default 1000000, sim.max_rows'\n"
    "                     default; about 185 bytes of memory a row); a longer file is refused\n"
    "  -q, --quiet        no \"wrote ...\" line\n"
    "  -h, --help         this help\n"
    "\n"
    "exit status: 0 success, 1 input or output error, 2 usage error\n"
    "\n"
    "example:\n"
    "  pneudrive run examples/paper.json -o out/paper.csv\n"
    "  pneudrive plot out/paper.csv --plot out/paper.pdf\n"
    "  pneudrive run examples/afe.json -o out/afe.csv\n"
    "  pneudrive plot out/paper.csv --with out/afe.csv --phase --target 363mm --plot fig1.png\n";

int cli_plot_check(const char *path, const char *size, pneu_plot_options *opt) {
  if (opt) {
    pneu_plot_default_options(opt);
    /* the boxes of the figure's text, for a layout check (tests/cli/plot_layout.sh) */
    const char *labels = getenv("PNEUDRIVE_PLOT_LABELS");
    if (labels && *labels) opt->labels = labels;
  }
  if (pneu_plot_format_of(path) == PNEU_PLOT_NONE) {
    cli_error("--plot %s: unknown plot format; the name must end in .png, .svg or .pdf", path);
    return CLI_USAGE;
  }
  if (size) {
    char *end;
    long w = strtol(size, &end, 10), h = 0;
    int ok = end != size && (*end == 'x' || *end == 'X');
    if (ok) {
      const char *hs = end + 1;
      h = strtol(hs, &end, 10);
      ok = end != hs && *end == '\0';
    }
    if (!ok || w < 200 || h < 150 || w > 20000 || h > 20000) {
      cli_error("--plot-size %s: expected WxH with 200 <= W <= 20000 and 150 <= H <= 20000, "
                "e.g. 1600x1200",
                size);
      return CLI_USAGE;
    }
    if (pneu_plot_format_of(path) == PNEU_PLOT_PNG && w * h > PNEU_PLOT_MAX_PIXELS) {
      cli_error("--plot-size %s: %ld pixels, more than %d for a PNG (drawn in memory: a %ld MB "
                "image); e.g. 8000x5000, or an SVG or PDF", size, w * h, PNEU_PLOT_MAX_PIXELS,
                4 * w * h >> 20);
      return CLI_USAGE;
    }
    if (opt) {
      opt->width = (int)w;
      opt->height = (int)h;
    }
  }
  return CLI_OK;
}

int cli_plot_write(const pneu_trace *tr, const pneu_report *rep, const char *path,
                   const char *size, const char *title, int quiet, const cli_units *cu) {
  pneu_plot_options opt;
  if (cli_plot_check(path, size, &opt)) return CLI_FAIL;
  opt.title = title;
  if (cu) opt.units = cu->set, opt.gauge = cu->gauge, opt.p_atm = cu->p_atm;
  pneu_error err;
  if (pneu_plot_write(tr, rep, path, &opt, &err)) {
    cli_error("%s", err.message);
    return CLI_FAIL;
  }
  if (!quiet) cli_out_note("  wrote %s (plot)", path);
  return CLI_OK;
}

typedef struct plot_opts {
  const char *title, *target, *accuracy;
  const char *with[PNEU_PLOT_MAX_TRAJECTORIES - 1];
  int nwith, phase;
  int max_rows; /* of each CSV read (issue 21: a 1.5 M-row CSV took 323 MB) */
  int units;    /* --units: pneu_unit_set of Fig. 6's axes */
} plot_opts;

/* plot's own options (a cli_own_fn): --title TEXT, --phase, --with CSV, --target, --accuracy. */
static int plot_opt(cli_args *c, int argc, char **argv, int *i, int *missing) {
  plot_opts *o = c->user;
  const char *v;
  if (cli_flag_opt(argv, *i, "--phase", &o->phase)) return CLI_OK;
  const int urc = cli_units_opt(argc, argv, i, missing, &o->units);
  if (urc != CLI_NEXT) return urc;
  if (cli_opt(argc, argv, i, "--max-rows", NULL, &v, missing))
    return *missing ? CLI_OK : cli_count_option("--max-rows", v, 1, 1000000000, &o->max_rows);
  if (cli_str_opt(argc, argv, i, "--with", &v, missing)) {
    if (*missing) return CLI_OK;
    if (o->nwith >= PNEU_PLOT_MAX_TRAJECTORIES - 1) {
      cli_error("plot: --with %s: at most %d more traces", v, PNEU_PLOT_MAX_TRAJECTORIES - 1);
      return CLI_USAGE;
    }
    o->with[o->nwith++] = v;
    return CLI_OK;
  }
  if (cli_str_opt(argc, argv, i, "--title", &o->title, missing) ||
      cli_str_opt(argc, argv, i, "--target", &o->target, missing) ||
      cli_str_opt(argc, argv, i, "--accuracy", &o->accuracy, missing))
    return CLI_OK;
  return CLI_NEXT;
}

/* A CSV of at most max_rows rows; the error says how to raise it. */
static pneu_status read_trace(pneu_trace *tr, const char *path, int max_rows, pneu_error *err) {
  const pneu_status st = pneu_trace_read_csv_max(tr, path, (size_t)max_rows, err);
  if (st == PNEU_ELIMIT) {
    char msg[sizeof err->message + 80];
    snprintf(msg, sizeof msg, "%s; plot reads at most %d (--max-rows N raises it)", err->message,
             max_rows);
    pneu_error_set(err, st, "%s", msg);
  }
  return st;
}

static int length_arg(const char *name, const char *v, double *out) {
  pneu_error err;
  if (!v) return CLI_OK;
  if (pneu_units_convert(v, "m", 0, 101325.0, out, &err) || !(*out >= 0) || !isfinite(*out)) {
    cli_error("plot: %s \"%s\" is not a length >= 0 (e.g. \"363 mm\")", name, v);
    return CLI_USAGE;
  }
  return CLI_OK;
}

/* The CSV and the --with traces in one figure: Fig. 1 (phase, with target and accuracy) or
 * Fig. 6 with the others drawn over the first. */
static int plot_traces(const char *csv, const plot_opts *o, const cli_args *a, int phase,
                       double target, double accuracy) {
  if (!a->plot) {
    cli_error("plot: %s needs --plot FILE", phase ? "--phase" : "--with");
    return CLI_USAGE;
  }
  const char *ins[PNEU_PLOT_MAX_TRAJECTORIES] = {csv};
  const int n = 1 + o->nwith;
  for (int k = 1; k < n; ++k) ins[k] = o->with[k - 1];
  int rc;
  if ((rc = cli_check_plot(a)) || (rc = cli_check_outputs("plot", ins, n, &a->plot, 1)))
    return rc;
  pneu_plot_options opt;
  if (cli_plot_check(a->plot, a->plot_size, &opt)) return CLI_USAGE;
  opt.title = o->title ? o->title : phase ? NULL : cli_file_name(csv);
  opt.units = o->units;
  pneu_trace tr[PNEU_PLOT_MAX_TRAJECTORIES];
  pneu_plot_trajectory tj[PNEU_PLOT_MAX_TRAJECTORIES];
  pneu_error err;
  int nread = 0;
  for (int k = 0; k < n && rc == CLI_OK; ++k, ++nread) {
    pneu_trace_init(&tr[k]);
    if (read_trace(&tr[k], ins[k], o->max_rows, &err)) {
      cli_error("%s", err.message);
      rc = CLI_FAIL;
    }
    tj[k] = (pneu_plot_trajectory){&tr[k], cli_file_name(ins[k])};
  }
  if (rc == CLI_OK) {
    cli_out_begin();
    if (phase ? pneu_plot_phase(tj, n, target, accuracy, a->plot, &opt, &err)
              : pneu_plot_write_overlay(tj, n, NULL, a->plot, &opt, &err)) {
      cli_error("%s", err.message);
      rc = CLI_FAIL;
    } else if (!a->quiet) {
      cli_out_note("  wrote %s (plot)", a->plot);
    }
    rc = cli_out_end(rc);
  }
  for (int k = 0; k < nread; ++k) pneu_trace_free(&tr[k]);
  return rc;
}

/* --phase: Fig. 1 of the CSV and the --with traces. */
static int plot_phase(const char *csv, const plot_opts *o, const cli_args *a) {
  double target = NAN, accuracy = NAN;
  int rc;
  if ((rc = length_arg("--target", o->target, &target)) ||
      (rc = length_arg("--accuracy", o->accuracy, &accuracy)))
    return rc;
  return plot_traces(csv, o, a, 1, target, accuracy);
}

int cli_plot(int argc, char **argv) {
  plot_opts po = {.max_rows = 1000000};
  cli_args a = {.cmd = "plot",
                .help = plot_help,
                .accept = CLI_ARG_QUIET | CLI_ARG_PLOT | CLI_ARG_REPORT,
                .own = plot_opt,
                .user = &po};
  const char *title = NULL;
  int rc = cli_parse_args(&a, argc, argv);
  if (rc || a.help_shown) return rc;
  const char *csv = a.config, *plot = a.plot;
  if (!csv) {
    cli_error("plot: missing RESULT.csv (try pneudrive plot --help)");
    return CLI_USAGE;
  }
  title = po.title;
  if (po.phase) {
    if (a.report) {
      cli_error("plot: --phase draws Fig. 1; --report is for one trace without it");
      return CLI_USAGE;
    }
    return plot_phase(csv, &po, &a);
  }
  if (po.target || po.accuracy) {
    cli_error("plot: --target and --accuracy need --phase");
    return CLI_USAGE;
  }
  if (po.nwith) {
    if (a.report) {
      cli_error("plot: --with draws several traces; --report is for one trace without it");
      return CLI_USAGE;
    }
    return plot_traces(csv, &po, &a, 0, NAN, NAN);
  }
  if (!plot && !a.report) {
    cli_error("plot: nothing to do; give --plot FILE (and/or --report)");
    return CLI_USAGE;
  }
  if ((rc = cli_check_plot(&a)) || (rc = cli_check_outputs("plot", &csv, 1, &a.plot, 1)))
    return rc;

  pneu_trace tr;
  pneu_trace_init(&tr);
  pneu_error err;
  pneu_report rep;
  if (read_trace(&tr, csv, po.max_rows, &err)) {
    cli_error("%s", err.message);
    rc = CLI_FAIL;
  } else if (pneu_report_analyse(&tr, NULL, &rep, &err)) {
    cli_error("%s: %s", csv, err.message);
    rc = CLI_FAIL;
  } else {
    cli_out_begin();
    const cli_units cu = {po.units, 0, 101325.0}; /* absolute: a CSV names no reference */
    if (plot)
      rc = cli_plot_write(&tr, &rep, plot, a.plot_size, title ? title : cli_file_name(csv), a.quiet,
                          &cu);
    if (a.report) cli_print_report(&rep, NULL, NULL);
    rc = cli_out_end(rc);
  }
  pneu_trace_free(&tr);
  return rc;
}
