/* pneudrive sweep: one cycle at every point of a parameter grid, in parallel, as CSV. */
#define _POSIX_C_SOURCE 200809L /* POSIX interfaces */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "pneudrive/output.h"
#include "pneudrive/study_plot.h"
#include "pneudrive/sweep.h"

static const char sweep_help[] =
    "usage: pneudrive sweep CONFIG --vary KEY:LO:HI:N [--vary ...] [-o RESULT.csv] [--jobs N]\n"
    "                       [--feature NAME]... [--accuracy DL] [--plot FILE [--plot-size WxH]]\n"
    "                       [--set KEY=VALUE]... [--json] [--units si|engineering] [-q]\n"
    "\n"
    "Run one positioning cycle at every point of the grid the --vary axes span (all\n"
    "combinations, N evenly spaced values from LO to HI per axis, the last axis fastest), on\n"
    "several threads, and write one CSV row per point: the axis values, whether the cycle\n"
    "came to rest, the times of commands B and D and of the stop, the final position and\n"
    "its error, the solver's steps, and the reason of a failed point. A point whose\n"
    "combination is invalid (e.g. x_slow past x_brake) or whose cycle fails is reported in\n"
    "its row; the others run.\n"
    "\n"
    "options:\n"
    "  --vary KEY:LO:HI:N  a swept parameter, its bounds (units allowed) and number of values\n"
    "  -o, --output FILE   write the CSV (atomically); without it only the summary is printed\n"
    "  --jobs N            threads (default: one per processor)\n"
    "  --feature NAME      add a column with a cycle feature, as in fit's targets:\n"
    "                      STAGE.FIELD with STAGE acceleration|steady|deceleration|positioning|\n"
    "                      braking and FIELD t_start_s|t_end_s|v_mean_m_s|v_max_m_s|v_min_m_s|\n"
    "                      p1_end_Pa|p2_end_Pa|p1_mean_Pa|p2_mean_Pa|x_end_m (repeatable; each\n"
    "                      cycle is then recorded and analysed: slower)\n"
    "  --accuracy DL       the summary's shortest cycle only among |error| <= DL, e.g. 0.5mm\n"
    "  --units si|engineering  the CSV's and the summary's units (default sim.units, si):\n"
    "                      engineering gives the swept values, x_stop and error in mm, bar (gauge if\n"
    "                      sim.pressure_reference = gauge: then a column p_atm[bar]), degC,\n"
    "                      l/min; each column's header names its unit\n"
    "  --plot FILE         draw a design chart, FILE.png (1600x1200), FILE.svg or FILE.pdf:\n"
    "                      1 axis: cycle time at rest t_stop [s] (left) and positioning error\n"
    "                      [mm] (right) against the axis, the +-DL band of --accuracy shaded;\n"
    "                      2 axes: map of t_stop (first axis on x, second on y) with a colour\n"
    "                      bar and, with --accuracy, the contour |error| = DL; points not at\n"
    "                      rest or failed in grey, the shortest cycle marked (1 or 2 --vary)\n"
    "  --json              print the summary as JSON instead of text: the counts, the error\n"
    "                      range at rest and the shortest cycle with its axis values, in the\n"
    "                      --units set with a \"units\" block\n"
    "  --plot-size WxH     plot size in pixels (PNG, SVG) or points (PDF)\n"
    "  --set KEY=VALUE     override a parameter of CONFIG first (repeatable)\n"
    "  -q, --quiet         no summary\n"
    "\n"
    "exit status: 0 success (also when some points failed: see their rows), 1 input or output\n"
    "error, 2 usage error\n"
    "\n"
    "example:\n"
    "  pneudrive sweep examples/paper.json --vary control.x_slow:280mm:340mm:13 \\\n"
    "      --vary valve.supply.d:5mm:8mm:7 -o out/sweep.csv\n"
    "  pneudrive sweep examples/paper.json --vary control.x_slow:280mm:345mm:14 \\\n"
    "      --vary control.x_brake:346mm:366mm:11 --accuracy 0.5mm --plot out/sweep.png\n";

typedef struct sweep_opts {
  pneu_sweep_axis axes[PNEU_FIT_MAX_FREE];
  int naxes;
  int jobs;
  double accuracy; /* [m] for the summary's shortest cycle; infinite: any */
  const char *features[PNEU_SWEEP_MAX_FEATURES];
  int nfeatures;
  int units;    /* --units: pneu_unit_set */
  cli_units cu; /* the outputs' units (once the drive is read) */
  int json;     /* --json: the summary as JSON */
} sweep_opts;

/* --vary KEY:LO:HI:N: N after the last colon, the rest as fit's --free. */
static int vary_option(sweep_opts *o, const char *value) {
  if (o->naxes >= PNEU_FIT_MAX_FREE) {
    cli_error("sweep: at most %d --vary axes", PNEU_FIT_MAX_FREE);
    return CLI_USAGE;
  }
  const char *colon = strrchr(value, ':');
  char range[256];
  int colons = 0;
  for (const char *c = value; *c; ++c) colons += *c == ':';
  if (colons != 3 || (size_t)(colon - value) >= sizeof range) {
    cli_error("--vary: \"%s\" is not KEY:LO:HI:N (e.g. control.x_slow:280mm:340mm:13)", value);
    return CLI_USAGE;
  }
  memcpy(range, value, (size_t)(colon - value));
  range[colon - value] = '\0';
  pneu_sweep_axis *ax = &o->axes[o->naxes];
  int rc = cli_count_option("--vary N", colon + 1, 1, PNEU_SWEEP_MAX_POINTS, &ax->n);
  if (rc) return rc;
  int nfree = 0;
  rc = cli_free_option("sweep", "--vary", range, &ax->range, &nfree);
  if (rc) return rc;
  ++o->naxes;
  return CLI_OK;
}

/* sweep's own options (a cli_own_fn); c->user is the sweep_opts. */
static int sweep_opt(cli_args *c, int argc, char **argv, int *i, int *missing) {
  sweep_opts *o = c->user;
  const char *v;
  if (cli_flag_opt(argv, *i, "--json", &o->json)) return CLI_OK;
  if (cli_opt(argc, argv, i, "--vary", NULL, &v, missing))
    return *missing ? CLI_OK : vary_option(o, v);
  int rc = cli_accuracy_opt(argc, argv, i, missing, &o->accuracy);
  if (rc != CLI_NEXT) return rc;
  if ((rc = cli_units_opt(argc, argv, i, missing, &o->units)) != CLI_NEXT) return rc;
  if (cli_opt(argc, argv, i, "--feature", NULL, &v, missing)) {
    if (*missing) return CLI_OK;
    if (o->nfeatures >= PNEU_SWEEP_MAX_FEATURES) {
      cli_error("sweep: at most %d --feature columns", PNEU_SWEEP_MAX_FEATURES);
      return CLI_USAGE;
    }
    o->features[o->nfeatures++] = v;
    return CLI_OK;
  }
  if (cli_opt(argc, argv, i, "--jobs", NULL, &v, missing))
    return *missing ? CLI_OK : cli_count_option("--jobs", v, 1, 256, &o->jobs);
  return CLI_NEXT;
}

static void csv_head(FILE *f, const sweep_opts *o) {
  for (int j = 0; j < o->naxes; ++j) cli_csv_param_head(f, &o->axes[j].range, &o->cu);
  cli_csv_patm_head(f, &o->cu);
  fputs("status,stopped,", f);
  cli_csv_cycle_head(f, &o->cu);
  for (int k = 0; k < o->nfeatures; ++k) fprintf(f, "%s,", o->features[k]);
  fputs("message\n", f);
}

static void csv_row(FILE *f, const sweep_opts *o, const pneu_sweep_point *p) {
  for (int j = 0; j < o->naxes; ++j) cli_csv_param(f, &o->axes[j].range, p->value[j], &o->cu);
  cli_csv_patm(f, &o->cu);
  if (p->status) {
    fprintf(f, "%s,,,,,,,,", pneu_strerror(p->status));
    for (int k = 0; k < o->nfeatures; ++k) fputc(',', f);
    cli_csv_text(f, p->message);
  } else {
    fprintf(f, "ok,%d,", p->res.stopped);
    cli_csv_cycle(f, &p->res, &o->cu);
    cli_csv_nums(f, p->feature, o->nfeatures);
  }
  fputc('\n', f);
}

/* The summary: counts, speed, and the shortest cycle that came to rest within the accuracy. */
static void summary(const sweep_opts *o, const pneu_sweep_tally *t, size_t n, double seconds,
                    int jobs) {
  const pneu_sweep_summary sm = pneu_sweep_tally_summary(t);
  printf("  %zu cycles in %.3f s on %d thread%s (%.0f cycles/s); %zu failed, %zu not at rest\n",
         n, seconds, jobs, jobs == 1 ? "" : "s", (double)n / fmax(seconds, 1e-9), sm.failed,
         sm.moving);
  if (sm.all_same)
    printf("  note: every point gave the same cycle; do the swept parameters act at this model\n"
           "  level? (control.x_slow, x_brake and x_close act at the program level only)\n");
  if (sm.at_rest)
    printf("  error at rest from %+.3f mm to %+.3f mm\n", 1e3 * sm.error_lo, 1e3 * sm.error_hi);
  if (sm.best == n) {
    if (sm.at_rest && isfinite(o->accuracy))
      printf("  no cycle at rest within +-%.3g mm\n", 1e3 * o->accuracy);
    return;
  }
  const pneu_sweep_point *b = &t->best;
  printf("  shortest cycle%s %.4f s (error %+.3f mm) at",
         isfinite(o->accuracy) ? " within the accuracy" : "", b->res.t_stop, 1e3 * b->res.error);
  for (int j = 0; j < o->naxes; ++j) {
    const char *u;
    const double v = cli_shown(&o->cu, cli_range_unit(&o->axes[j].range), b->value[j], &u);
    printf("%s %s = %.6g %s", j ? "," : "", o->axes[j].range.key, v, u);
  }
  printf("\n");
}

/* The summary as JSON (--json), in the unit set. */
static void summary_json(const sweep_opts *o, const pneu_sweep_tally *t, size_t n,
                         const char *config) {
  FILE *f = stdout;
  const cli_units *cu = &o->cu;
  const pneu_sweep_summary sm = pneu_sweep_tally_summary(t);
  fputs("{\n  ", f);
  cli_units_json(f, cu, ",\n  \"config\": ");
  cli_json_str(f, config);
  fputs(",\n  \"axes\": [", f);
  for (int j = 0; j < o->naxes; ++j) {
    const pneu_fit_free *r = &o->axes[j].range;
    const char *u;
    cli_shown(cu, cli_range_unit(r), 0, &u);
    fprintf(f, "%s\n    {\"key\": ", j ? "," : "");
    cli_json_str(f, r->key);
    fprintf(f, ", \"unit\": \"%s\", \"lo\": ", u);
    cli_json_num(f, cu, cli_shown(cu, cli_range_unit(r), r->lo, NULL));
    fputs(", \"hi\": ", f);
    cli_json_num(f, cu, cli_shown(cu, cli_range_unit(r), r->hi, NULL));
    fprintf(f, ", \"n\": %d}", o->axes[j].n);
  }
  fprintf(f, "\n  ],\n  \"points\": %zu, \"at_rest\": %zu, \"not_at_rest\": %zu, \"failed\": %zu, "
             "\"within\": %zu, \"all_same\": %s,\n  ", n, sm.at_rest, sm.moving, sm.failed,
          sm.within, sm.all_same ? "true" : "false");
  cli_json_key(f, cu, "accuracy_m", isfinite(o->accuracy) ? o->accuracy : NAN, ", ");
  cli_json_key(f, cu, "error_lo_m", sm.at_rest ? sm.error_lo : NAN, ", ");
  cli_json_key(f, cu, "error_hi_m", sm.at_rest ? sm.error_hi : NAN, ",\n  \"best\": ");
  if (sm.best == n) {
    fputs("null\n}\n", f);
    return;
  }
  const pneu_sweep_point *b = &t->best;
  fputs("{", f);
  cli_json_key(f, cu, "t_stop_s", b->res.t_stop, ", ");
  cli_json_key(f, cu, "error_m", b->res.error, ", \"values\": {");
  for (int j = 0; j < o->naxes; ++j) {
    fputs(j ? ", " : "", f);
    cli_json_str(f, o->axes[j].range.key);
    fputs(": ", f);
    cli_json_num(f, cu, cli_shown(cu, cli_range_unit(&o->axes[j].range), b->value[j], NULL));
  }
  fputs("}}\n}\n", f);
}

/* ---- the sweep, streamed ----------------------------------------------------------------- */

/* The points go through a buffer of CHUNK (issue 21: memory independent of the points): each
 * chunk runs on the sweep's threads, its rows go to the CSV and into the tally. Only --plot
 * keeps every point (its grid is drawn whole; at most PNEU_SWEEP_MAX_POINTS). Under MPI the
 * ranks' points are gathered on rank 0 first, as before (docs/cluster.md). */
enum { CHUNK = 2048 };

typedef struct sweep_stream {
  const pneu_params *p;
  const sweep_opts *o;
  size_t n;
  const pneu_sweep_point *gathered; /* MPI: every point, else NULL (run here) */
  pneu_sweep_point *buf;            /* CHUNK points */
  pneu_sweep_point *all;            /* --plot: every point, else NULL */
  pneu_sweep_tally *tally;
  cli_meter *meter;
  size_t done;
} sweep_stream;

static void chunk_progress(void *user, size_t done, size_t total) {
  (void)total;
  sweep_stream *ss = user;
  cli_meter_update(ss->meter, ss->done + done, ss->n);
}

static pneu_status run_points(sweep_stream *ss, FILE *f, pneu_error *err) {
  if (f) csv_head(f, ss->o);
  for (size_t first = 0; first < ss->n; first += CHUNK) {
    const size_t m = ss->n - first < CHUNK ? ss->n - first : CHUNK;
    const pneu_sweep_point *pts = ss->gathered ? ss->gathered + first : ss->buf;
    if (!ss->gathered) {
      const sweep_opts *o = ss->o;
      const pneu_sweep_options so = {.jobs = o->jobs, .features = o->features,
                                     .nfeatures = o->nfeatures, .first = first, .count = m,
                                     .chunk = 1,
                                     .progress = ss->meter->on ? chunk_progress : NULL,
                                     .progress_user = ss};
      pneu_status st = pneu_sweep_run(ss->p, o->axes, o->naxes, &so, ss->buf, err);
      ss->done += m;
      if (st) return st;
    }
    for (size_t k = 0; k < m; ++k) {
      if (f) csv_row(f, ss->o, &pts[k]);
      pneu_sweep_tally_add(ss->tally, &pts[k], first + k);
      if (ss->all) ss->all[first + k] = pts[k];
    }
    if (f && ferror(f)) break; /* the output failed: no more cycles for it */
  }
  return PNEU_OK;
}

typedef struct sweep_csv {
  sweep_stream *ss;
  const char *path; /* for messages */
} sweep_csv;

static pneu_status write_csv(FILE *f, void *ctx, pneu_error *err) {
  const sweep_csv *w = ctx;
  pneu_status st = run_points(w->ss, f, err);
  return st ? st : cli_stream_status(f, w->path, err);
}

/* The points of this MPI rank (cli_run_shared), when there are several ranks. */
typedef struct sweep_share {
  const pneu_params *p;
  const sweep_opts *o;
} sweep_share;

static pneu_status sweep_run_share(void *user, size_t first, size_t count,
                                   pneu_sweep_progress_fn progress, void *progress_user,
                                   pneu_sweep_point *pt, pneu_error *err) {
  const sweep_share *sh = user;
  const sweep_opts *o = sh->o;
  const pneu_sweep_options so = {.jobs = o->jobs, .features = o->features,
                                 .nfeatures = o->nfeatures, .first = first, .count = count,
                                 .progress = progress, .progress_user = progress_user};
  return pneu_sweep_run(sh->p, o->axes, o->naxes, &so, pt, err);
}

int cli_sweep(int argc, char **argv) {
  sweep_opts o = {.jobs = 0, .accuracy = INFINITY, .units = -1};
  cli_args a = {.cmd = "sweep",
                .help = sweep_help,
                .accept = CLI_ARG_QUIET | CLI_ARG_OUTPUT | CLI_ARG_SET | CLI_ARG_PLOT,
                .own = sweep_opt,
                .user = &o};
  int rc = cli_parse_args(&a, argc, argv);
  if (rc || a.help_shown) return rc;
  if (!a.config || o.naxes == 0) {
    cli_error("sweep: need CONFIG and at least one --vary (try pneudrive sweep --help)");
    return CLI_USAGE;
  }
  if (a.plot && o.naxes > 2) {
    cli_error("sweep: --plot draws 1 or 2 --vary axes, not %d", o.naxes);
    return CLI_USAGE;
  }
  if ((rc = cli_check_plot(&a))) return rc;
  const char *outs[2] = {a.output, a.plot};
  if ((rc = cli_check_outputs("sweep", &a.config, 1, outs, 2))) return rc;
  const size_t n = pneu_sweep_size(o.axes, o.naxes);
  if (n == 0) {
    cli_error("sweep: the grid has more than %d points", PNEU_SWEEP_MAX_POINTS);
    return CLI_USAGE;
  }
  pneu_params p;
  rc = cli_load(&p, a.config, a.sets, a.nsets);
  for (int j = 0; !rc && j < o.naxes; ++j) rc = cli_resolve_free("--vary", &p, &o.axes[j].range, 1);
  if (rc) return rc;
  o.units = cli_units_set(o.units, &p);
  o.cu = cli_units_of(o.units, &p);
  pneu_error err;
  cli_meter meter;
  sweep_stream ss = {.p = &p, .o = &o, .n = n, .meter = &meter};
  pneu_sweep_point *gathered = NULL;
  ss.buf = malloc((n < CHUNK ? n : CHUNK) * sizeof *ss.buf);
  ss.tally = malloc(sizeof *ss.tally);
  if (a.plot) ss.all = malloc(n * sizeof *ss.all);
  rc = CLI_FAIL;
  if (!ss.buf || !ss.tally || (a.plot && !ss.all)) {
    cli_error("out of memory for %zu points", n);
    goto done;
  }
  pneu_sweep_tally_init(ss.tally, o.accuracy);
  double seconds = 0.0;
  if (cli_mpi_size() > 1) { /* every rank runs its share, rank 0 gathers them all */
    gathered = calloc(n, sizeof *gathered);
    if (!gathered) {
      cli_error("out of memory for %zu points", n);
      goto done;
    }
    sweep_share sh = {&p, &o};
    rc = cli_run_shared("sweep: points", a.quiet, n, gathered, sweep_run_share, &sh, &seconds);
    if (rc || cli_mpi_rank() > 0) goto done;
    ss.gathered = gathered;
  }
  cli_meter_start(&meter, "sweep: points", a.quiet || o.json || ss.gathered);
  const double t0 = cli_now_s();
  cli_out_begin(); /* the CSV and the plot are committed together, after both are written */
  rc = CLI_OK;
  if (a.output) {
    sweep_csv w = {&ss, a.output};
    rc = cli_write_rows(a.output, write_csv, &w, n, a.quiet || o.json);
  } else if (run_points(&ss, NULL, &err)) {
    cli_error("%s", err.message);
    rc = CLI_FAIL;
  }
  cli_meter_clear(&meter);
  if (!ss.gathered) seconds = cli_now_s() - t0;
  if (rc == CLI_OK && o.json) {
    summary_json(&o, ss.tally, n, a.config);
  } else if (rc == CLI_OK && !a.quiet) {
    printf("pneudrive sweep %s: %d axes, %zu points\n", a.config, o.naxes, n);
    summary(&o, ss.tally, n, seconds, pneu_sweep_jobs(o.jobs, n));
  }
  if (a.plot && rc == CLI_OK) {
    pneu_plot_options po;
    char title[512];
    cli_plot_check(a.plot, a.plot_size, &po); /* checked above */
    snprintf(title, sizeof title, "pneudrive sweep %s", cli_file_name(a.config));
    po.title = title;
    const pneu_sweep_summary sm = pneu_sweep_tally_summary(ss.tally);
    if (pneu_plot_sweep(ss.all, o.axes, o.naxes, &sm, a.plot, &po, &err)) {
      cli_error("%s", err.message);
      rc = CLI_FAIL;
    } else if (!a.quiet && !o.json) {
      cli_out_note("  wrote %s (plot)", a.plot);
    }
  }
  rc = cli_out_end(rc);
done:
  free(ss.buf), free(ss.tally), free(ss.all), free(gathered);
  return rc;
}
