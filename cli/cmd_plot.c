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
    "[bar, absolute], (c) temperatures T1, T2 [K], (d) spool displacements [mm] and braking\n"
    "force [N]. The five stages (acceleration, steady, deceleration, positioning, braking) are\n"
    "recovered from the trace's stage column and drawn as dashed lines named on every panel.\n"
    "The file is written atomically (temporary file + rename).\n"
    "\n"
    "options:\n"
    "  --plot FILE        FILE.png (default 1600x1200 px), FILE.svg or FILE.pdf (A4 landscape)\n"
    "  --plot-size WxH    size in pixels (PNG, SVG) or points (PDF)\n"
    "  --title TEXT       figure title (default: the CSV's name)\n"
    "  --report           also print the five-stage report of the trace\n"
    "  -q, --quiet        no \"wrote ...\" line\n"
    "  -h, --help         this help\n"
    "\n"
    "exit status: 0 success, 1 input or output error, 2 usage error\n"
    "\n"
    "example:\n"
    "  pneudrive run examples/paper.json -o out/paper.csv\n"
    "  pneudrive plot out/paper.csv --plot out/paper.pdf\n";

int cli_plot_write(const pneu_trace *tr, const pneu_report *rep, const char *path,
                   const char *size, const char *title, int quiet) {
  pneu_plot_options opt;
  if (cli_plot_check(path, size, &opt)) return CLI_FAIL;
  opt.title = title;
  pneu_error err;
  if (pneu_plot_write(tr, rep, path, &opt, &err)) {
    cli_error("%s", err.message);
    return CLI_FAIL;
  }
  if (!quiet) cli_out_note("  wrote %s (plot)", path);
  return CLI_OK;
}

/* "%*.*f" or a dash for NaN; values that round to zero print as 0, not -0. */
static void cell(double v, int width, int prec) {
  if (isfinite(v))
    printf(" %*.*f", width, prec, fabs(v) < 0.5 * pow(10.0, -prec) ? 0.0 : v);
  else
    printf(" %*s", width, "-");
}

void cli_print_report(const pneu_report *rep, const pneu_result *res) {
  printf("five-stage report (settled: |a| <= %g m/s^2 for %g s)\n", rep->options.a_settle,
         rep->options.t_settle);
  printf("  %-13s %8s %8s %8s %8s %8s %8s %8s %8s\n", "stage", "start", "end", "v_mean", "v_max",
         "v_min", "p1_end", "p2_end", "x_end");
  printf("  %-13s %8s %8s %8s %8s %8s %8s %8s %8s\n", "", "[s]", "[s]", "[m/s]", "[m/s]", "[m/s]",
         "[bar]", "[bar]", "[mm]");
  for (int s = 0; s < PNEU_STAGE_COUNT; ++s) {
    const pneu_stage_report *st = &rep->stage[s];
    printf("  %-13s", pneu_stage_name(s));
    if (!st->present) {
      printf(" %8s  (not reached)\n", "-");
      continue;
    }
    cell(st->t_start, 8, 4);
    cell(st->t_end, 8, 4);
    cell(st->v_mean, 8, 4);
    cell(st->v_max, 8, 4);
    cell(st->v_min, 8, 4);
    cell(st->p1_end * 1e-5, 8, 3);
    cell(st->p2_end * 1e-5, 8, 3);
    cell(st->x_end * 1e3, 8, 2);
    printf("\n");
  }
  printf("  pressures absolute;");
  if (rep->stopped)
    printf(" at rest braked at t = %.4f s, x = %.2f mm", rep->t_stop, rep->x_stop * 1e3);
  else
    printf(" not at rest by t = %.4f s, x = %.2f mm", rep->t_last, rep->x_stop * 1e3);
  if (res && isfinite(res->x_target))
    printf(" (target %.2f mm, error %+.2f mm)", res->x_target * 1e3, res->error * 1e3);
  printf("\n");
}

/* plot's own option (a cli_own_fn): --title TEXT into c->user. */
static int plot_opt(cli_args *c, int argc, char **argv, int *i, int *missing) {
  return cli_str_opt(argc, argv, i, "--title", c->user, missing) ? CLI_OK : CLI_NEXT;
}

int cli_plot(int argc, char **argv) {
  const char *title = NULL;
  cli_args a = {.cmd = "plot",
                .help = plot_help,
                .accept = CLI_ARG_QUIET | CLI_ARG_PLOT | CLI_ARG_REPORT,
                .own = plot_opt,
                .user = &title};
  int rc = cli_parse_args(&a, argc, argv);
  if (rc || a.help_shown) return rc;
  const char *csv = a.config, *plot = a.plot;
  if (!csv) {
    cli_error("plot: missing RESULT.csv (try pneudrive plot --help)");
    return CLI_USAGE;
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
  if (pneu_trace_read_csv(&tr, csv, &err)) {
    cli_error("%s", err.message);
    rc = CLI_FAIL;
  } else if (pneu_report_analyse(&tr, NULL, &rep, &err)) {
    cli_error("%s: %s", csv, err.message);
    rc = CLI_FAIL;
  } else {
    cli_out_begin();
    if (plot) rc = cli_plot_write(&tr, &rep, plot, a.plot_size, title ? title : csv, a.quiet);
    if (a.report) cli_print_report(&rep, NULL);
    rc = cli_out_end(rc);
  }
  pneu_trace_free(&tr);
  return rc;
}
