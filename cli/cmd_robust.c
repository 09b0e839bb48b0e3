/* pneudrive robust: the cycle over a set of disturbed drives, its statistics and sensitivity. */
#define _POSIX_C_SOURCE 200809L /* POSIX interfaces */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "pneudrive/output.h"
#include "pneudrive/study_plot.h"
#include "pneudrive/robust.h"

static const char robust_help[] =
    "usage: pneudrive robust CONFIG --disturb KEY:LO:HI[:uniform|:normal:MEAN:SIGMA] ...\n"
    "                        [--samples N] [--method sobol|lhs|grid|corners] [--seed S]\n"
    "                        [--accuracy DL] [--jobs J] [--force] [--json] [-o RESULT.csv]\n"
    "                        [--plot FILE [--plot-size WxH]] [--set KEY=VALUE]... [-q]\n"
    "\n"
    "Run the positioning cycle over a set of disturbed drives: each --disturb a parameter\n"
    "(load mass, supply pressure, friction, external force, ...) with its range, uniform over\n"
    "it or normal with MEAN and SIGMA truncated to it. Prints, for the cycle time at rest and\n"
    "the final error, the mean, sigma, p5, p50, p95 and worst value, the fraction of samples\n"
    "at rest within +-DL, the worst samples with their parameters and the sensitivity ranking\n"
    "(standardised regression coefficients of a linear fit over the samples, with its R^2).\n"
    "The same seed gives the same samples and results for any --jobs and any number of MPI\n"
    "ranks (mpirun -n N pneudrive robust ...: docs/cluster.md).\n"
    "\n"
    "options:\n"
    "  --disturb SPEC     a disturbed parameter: KEY:LO:HI (units allowed), optionally\n"
    "                     :uniform (the default) or :normal:MEAN:SIGMA (repeatable, 1 to 16)\n"
    "  --samples N        samples (default 256; grid: floor(N^(1/d)) values per parameter;\n"
    "                     corners: 2^d, N ignored); more than 100000 need --force\n"
    "  --method M         sobol (default; Sobol' sequence, Joe-Kuo direction numbers,\n"
    "                     seeded digital shift), lhs (Latin hypercube), grid, corners\n"
    "  --seed S           seed of the design (default 1)\n"
    "  --accuracy DL      required positioning accuracy, e.g. 0.5mm (default 0.5 mm)\n"
    "  --jobs J           threads (default: one per processor)\n"
    "  --force            allow more than 100000 samples (at most 4000000)\n"
    "  --json             print the summary as JSON instead of text\n"
    "  --units si|engineering  the CSV's and --json's units (default sim.units, si):\n"
    "                     engineering gives the disturbances, x_stop and error in mm, bar (gauge if\n"
    "                     sim.pressure_reference = gauge: then a column p_atm[bar]), degC;\n"
    "                     each column's header names its unit\n"
    "  -o, --output FILE  write one CSV row per sample (atomically)\n"
    "  --plot FILE        histograms of the cycle time and of the error, and the error against\n"
    "                     the most influential disturbance (.png, .svg, .pdf)\n"
    "  --plot-size WxH    plot size in pixels (PNG, SVG) or points (PDF)\n"
    "  --set KEY=VALUE    override a parameter of CONFIG first (repeatable)\n"
    "  -q, --quiet        no summary and no progress line\n"
    "\n"
    "exit status: 0 success (also when some samples failed: see their rows), 1 input or output\n"
    "error, 2 usage error\n"
    "\n"
    "example:\n"
    "  pneudrive robust examples/paper.json --disturb carriage.mass:4kg:9kg \\\n"
    "      --disturb gas.p_supply:5.4bar:6.6bar --disturb carriage.F_ext:0N:60N \\\n"
    "      --samples 512 --json\n";

typedef struct robust_opts {
  pneu_disturbance dist[PNEU_FIT_MAX_FREE];
  int nd;
  pneu_robust_options ro;
  double accuracy;
  int json;
  const char *samples_text; /* checked against the limit after the design is known */
  int units;                /* --units: pneu_unit_set */
  cli_units cu;             /* the outputs' units (once the drive is read) */
} robust_opts;

static int robust_opt(cli_args *c, int argc, char **argv, int *i, int *missing) {
  robust_opts *o = c->user;
  const char *v;
  int rc = cli_accuracy_opt(argc, argv, i, missing, &o->accuracy);
  if (rc != CLI_NEXT) return rc;
  if ((rc = cli_units_opt(argc, argv, i, missing, &o->units)) != CLI_NEXT) return rc;
  if (cli_opt(argc, argv, i, "--samples", NULL, &v, missing)) {
    if (*missing) return CLI_OK;
    int n = 0;
    if ((rc = cli_count_option("--samples", v, 1, PNEU_ROBUST_HARD_MAX, &n))) return CLI_FAIL;
    o->ro.samples = (size_t)n;
    return CLI_OK;
  }
  rc = cli_design_opt(argc, argv, i, missing, "robust", o->dist, &o->nd, &o->ro.design, &o->ro.seed);
  if (rc != CLI_NEXT) return rc;
  if (cli_opt(argc, argv, i, "--jobs", NULL, &v, missing))
    return *missing ? CLI_OK : cli_count_option("--jobs", v, 1, 256, &o->ro.run.jobs);
  if (cli_flag_opt(argv, *i, "--force", &o->ro.force)) return CLI_OK;
  if (cli_flag_opt(argv, *i, "--json", &o->json)) return CLI_OK;
  return CLI_NEXT;
}

/* ---- output ------------------------------------------------------------------------------ */

static void csv_head(FILE *f, const robust_opts *o) {
  fputs("sample,", f);
  for (int j = 0; j < o->nd; ++j) cli_csv_param_head(f, &o->dist[j].range, &o->cu);
  cli_csv_patm_head(f, &o->cu);
  fputs("status,stopped,within,", f);
  cli_csv_cycle_head(f, &o->cu);
  fputs("message\n", f);
}

static void csv_row(FILE *f, const robust_opts *o, const pneu_sweep_point *p, size_t i) {
  fprintf(f, "%zu,", i);
  for (int j = 0; j < o->nd; ++j) cli_csv_param(f, &o->dist[j].range, p->value[j], &o->cu);
  cli_csv_patm(f, &o->cu);
  if (p->status) {
    fprintf(f, "%s,,0,,,,,,,", pneu_strerror(p->status));
    cli_csv_text(f, p->message);
  } else {
    const pneu_result *r = &p->res;
    fprintf(f, "ok,%d,%d,", r->stopped, pneu_result_within(r, o->accuracy));
    cli_csv_cycle(f, r, &o->cu);
  }
  fputc('\n', f);
}

/* A JSON number (null when not finite). */
static void json_num(double v) {
  if (isfinite(v))
    printf("%.10g", v);
  else
    fputs("null", stdout);
}

/* The statistics of a quantity named by its SI unit (error_m) in the set (error_mm). */
static void json_stats(const char *si_name, const pneu_robust_stats *s, double worst,
                       const cli_units *cu) {
  char name[48];
  const double k0 = cli_shown_key(cu, si_name, 0, name, sizeof name),
               k1 = cli_shown_key(cu, si_name, 1, name, sizeof name) - k0; /* a scale */
  printf("    \"%s\": {\"n\": %zu, \"mean\": ", name, s->n);
  json_num(k0 + k1 * s->mean);
  const double v[] = {k1 * s->sigma, k0 + k1 * s->p5, k0 + k1 * s->p50, k0 + k1 * s->p95,
                      k0 + k1 * worst};
  const char *k[] = {"sigma", "p5", "p50", "p95", "worst"};
  for (int i = 0; i < 5; ++i) {
    printf(", \"%s\": ", k[i]);
    json_num(v[i]);
  }
  fputs("}", stdout);
}

/* A JSON string of a key (keys are plain ASCII identifiers with dots) or message. */
static void json_str(const char *s) {
  putchar('"');
  for (; *s; ++s) {
    if (*s == '"' || *s == '\\')
      printf("\\%c", *s);
    else if ((unsigned char)*s < 0x20)
      printf("\\u%04x", (unsigned char)*s);
    else
      putchar(*s);
  }
  putchar('"');
}

static void print_json(const robust_opts *o, const pneu_robust_acc *acc,
                       const pneu_robust_summary *s, const char *config, int jobs, double secs) {
  const cli_units *cu = &o->cu;
  char key[48];
  printf("{\n  ");
  cli_units_json(stdout, cu, ",\n  \"config\": ");
  json_str(config);
  printf(",\n  \"method\": \"%s\", \"seed\": %llu, \"samples\": %zu, \"jobs\": %d, \"ranks\": %d,"
         " \"seconds\": %.3f,\n", pneu_robust_design_name(o->ro.design),
         (unsigned long long)o->ro.seed, s->n, jobs, cli_mpi_size(), secs);
  printf("  \"disturbances\": [");
  for (int j = 0; j < o->nd; ++j) {
    const pneu_disturbance *d = &o->dist[j];
    printf("%s\n    {\"key\": ", j ? "," : "");
    json_str(d->range.key);
    const char *ru = cli_range_unit(&d->range), *u;
    const double zero = cli_shown(cu, ru, 0, &u), one = cli_shown(cu, ru, 1, NULL) - zero;
    const int dg = cu->set == PNEU_UNITS_SI ? 10 : 15; /* converted: digits to read back */
    printf(", \"unit\": \"%s\", \"lo\": %.*g, \"hi\": %.*g, \"distribution\": \"%s\"", u,
           dg, cli_shown(cu, ru, d->range.lo, NULL), dg, cli_shown(cu, ru, d->range.hi, NULL),
           d->dist == PNEU_DIST_NORMAL ? "normal" : "uniform");
    if (d->dist == PNEU_DIST_NORMAL) /* sigma a width: scaled only */
      printf(", \"mean\": %.*g, \"sigma\": %.*g", dg, cli_shown(cu, ru, d->mean, NULL), dg,
             one * d->sigma);
    printf("}");
  }
  const double acc_shown = cli_shown_key(cu, "accuracy_m", s->accuracy, key, sizeof key);
  printf("\n  ],\n  \"%s\": %.10g, \"at_rest\": %zu, \"not_at_rest\": %zu, \"failed\": %zu,"
         " \"within\": %zu, \"supply_open\": %zu, \"fraction_within\": ", key, acc_shown,
         s->at_rest, s->moving, s->failed, s->within, s->open);
  json_num(s->fraction_within);
  printf(",\n  \"statistics\": {\n");
  json_stats("t_stop_s", &s->t_stop, s->t_stop.max, cu);
  printf(",\n");
  json_stats("error_m", &s->error, s->error_worst, cu);
  printf("\n  },\n  \"sensitivity\": {\"method\": \"standardised regression coefficients\", "
         "\"r2_error\": ");
  json_num(s->r2_error);
  printf(", \"r2_t_stop\": ");
  json_num(s->r2_t);
  printf(", \"ranking\": [");
  for (int a = 0; a < o->nd; ++a) {
    const int j = s->rank[a];
    printf("%s\n    {\"key\": ", a ? "," : "");
    json_str(o->dist[j].range.key);
    printf(", \"src_error\": ");
    json_num(s->src_error[j]);
    printf(", \"src_t_stop\": ");
    json_num(s->src_t[j]);
    printf("}");
  }
  printf("\n  ]},\n  \"worst\": [");
  for (int k = 0; k < s->nworst; ++k) {
    const pneu_sweep_point *p = pneu_robust_acc_worst(acc, k);
    printf("%s\n    {\"sample\": %zu, \"status\": \"%s\", \"stopped\": %d, \"t_stop_s\": ",
           k ? "," : "", s->worst[k], p->status ? pneu_strerror(p->status) : "ok",
           p->status ? 0 : p->res.stopped);
    json_num(p->status ? NAN : p->res.t_stop);
    const double e = cli_shown_key(cu, "error_m", p->status ? NAN : p->res.error_held, key,
                                   sizeof key);
    printf(", \"%s\": ", key);
    json_num(e);
    printf(", \"parameters\": {");
    for (int j = 0; j < o->nd; ++j) {
      printf("%s", j ? ", " : "");
      json_str(o->dist[j].range.key);
      const double v = cli_shown(cu, cli_range_unit(&o->dist[j].range), p->value[j], NULL);
      printf(cu->set == PNEU_UNITS_SI ? ": %.10g" : ": %.15g", v);
    }
    printf("}}");
  }
  printf("\n  ]\n}\n");
}


static void print_text(const robust_opts *o, const pneu_robust_acc *acc,
                       const pneu_robust_summary *s, const char *config, int jobs, double secs) {
  printf("pneudrive robust %s: %d disturbance%s, %zu samples (%s, seed %llu)\n", config, o->nd,
         o->nd == 1 ? "" : "s", s->n, pneu_robust_design_name(o->ro.design),
         (unsigned long long)o->ro.seed);
  printf("  %zu cycles in %.3f s on %d thread%s x %d rank%s (%.0f cycles/s); %zu failed, %zu not "
         "at rest\n", s->n, secs, jobs, jobs == 1 ? "" : "s", cli_mpi_size(),
         cli_mpi_size() == 1 ? "" : "s", (double)s->n / fmax(secs, 1e-9), s->failed, s->moving);
  printf("  %-12s %10s %10s %10s %10s %10s %10s\n", "", "mean", "sigma", "p5", "p50", "p95",
         "worst");
  const pneu_robust_stats *t = &s->t_stop, *e = &s->error;
  /* none at rest: no statistics (a word, never "nan": issue 21) */
  printf("  %-12s %10s %10s %10s %10s %10s %10s\n", "t_stop [s]", cli_num("%.4f", t->mean, "-"),
         cli_num("%.4f", t->sigma, "-"), cli_num("%.4f", t->p5, "-"), cli_num("%.4f", t->p50, "-"),
         cli_num("%.4f", t->p95, "-"), cli_num("%.4f", t->max, "-"));
  printf("  %-12s %10s %10s %10s %10s %10s %10s\n", "error [mm]", cli_num("%+.3f", 1e3 * e->mean, "-"),
         cli_num("%.3f", 1e3 * e->sigma, "-"), cli_num("%+.3f", 1e3 * e->p5, "-"),
         cli_num("%+.3f", 1e3 * e->p50, "-"), cli_num("%+.3f", 1e3 * e->p95, "-"),
         cli_num("%+.3f", 1e3 * s->error_worst, "-"));
  printf("  within +-%.3g mm: %zu of %zu (%.1f %%)", 1e3 * s->accuracy, s->within, s->n,
         100.0 * s->fraction_within);
  if (s->open)
    printf("; %zu at rest with the supply open (C not reached): not positioned", s->open);
  printf("\n");
  if (isfinite(s->r2_error) || isfinite(s->r2_t)) {
    printf("  sensitivity (standardised regression coefficients; R^2 %s for the error, %s for "
           "t_stop):\n", cli_num("%.3f", s->r2_error, "-"), cli_num("%.3f", s->r2_t, "-"));
    for (int a = 0; a < o->nd; ++a) {
      const int j = s->rank[a];
      printf("    %d. %-28s error %7s   t_stop %7s\n", a + 1, o->dist[j].range.key,
             cli_num("%+.3f", s->src_error[j], "-"), cli_num("%+.3f", s->src_t[j], "-"));
    }
  } else {
    printf("  sensitivity: none (it needs more than %d samples at rest)\n", o->nd + 1);
  }
  printf("  worst samples:\n");
  for (int k = 0; k < s->nworst; ++k) {
    const pneu_sweep_point *p = pneu_robust_acc_worst(acc, k);
    printf("    #%-6zu", s->worst[k]);
    if (p->status)
      printf(" failed (%s)", pneu_strerror(p->status));
    else if (!p->res.stopped)
      printf(" not at rest by t_end");
    else
      printf(" error %+.3f mm, t_stop %.4f s%s", 1e3 * p->res.error_held, p->res.t_stop,
             p->res.valves_final ? "" : " (supply open)");
    /* the disturbances in the engineering units: those given by --units, else absolute */
    const cli_units eng = {PNEU_UNITS_ENGINEERING, o->cu.gauge, o->cu.p_atm};
    for (int j = 0; j < o->nd; ++j) {
      const char *du;
      const double v = cli_shown(&eng, cli_range_unit(&o->dist[j].range), p->value[j], &du);
      printf("%s %s = %.4g %s", j ? "," : ":", o->dist[j].range.key, v, du);
    }
    putchar('\n');
  }
}

/* ---- the study, streamed ---------------------------------------------------------------- */

/* The samples go through a buffer of CHUNK points (issue 21: memory independent of the samples;
 * it grew by 0.6 kB a sample): each chunk's design points are computed, its cycles run on the
 * sweep's threads, its rows written to the CSV and its samples added to the summary; the plot
 * draws the first PLOT_SAMPLES samples (a prefix of a Sobol' sequence is itself evenly spread).
 * lhs keeps its whole design (its strata depend on it: 8 bytes per sample and disturbance).
 * Under MPI the ranks' samples are gathered on rank 0 first, as before (docs/cluster.md). */
enum { CHUNK = 2048, PLOT_SAMPLES = 10000 };

typedef struct robust_stream {
  const pneu_params *p;
  robust_opts *o;
  size_t n;                /* samples in all */
  const pneu_sweep_point *gathered; /* MPI: every sample, else NULL (run here) */
  const double *design;    /* lhs: the whole design, else NULL (computed a chunk at a time) */
  pneu_sweep_point *buf;   /* CHUNK points */
  double *u;               /* CHUNK x nd */
  pneu_robust_acc *acc, *plot_acc; /* the summary; the plotted prefix's (or NULL) */
  pneu_sweep_point *plot_pts; /* the plotted prefix (or NULL) */
  size_t nplot;
  cli_meter *meter;
  size_t done;             /* samples finished before this chunk */
} robust_stream;

static void chunk_progress(void *user, size_t done, size_t total) {
  (void)total;
  robust_stream *rs = user;
  cli_meter_update(rs->meter, rs->done + done, rs->n);
}

/* Run (or take from the gathered) samples first .. first + m - 1 into rs->buf. */
static pneu_status run_chunk(robust_stream *rs, size_t first, size_t m, pneu_error *err) {
  if (rs->gathered) {
    memcpy(rs->buf, rs->gathered + first, m * sizeof *rs->buf);
    return PNEU_OK;
  }
  const robust_opts *o = rs->o;
  const double *u = rs->design ? rs->design + first * (size_t)o->nd : rs->u;
  pneu_status st = rs->design ? PNEU_OK
                              : pneu_robust_design_range(o->dist, o->nd, o->ro.design,
                                                         o->ro.samples, o->ro.seed, first, m,
                                                         rs->u, err);
  if (st) return st;
  pneu_fit_free fr[PNEU_FIT_MAX_FREE];
  for (int j = 0; j < o->nd; ++j) fr[j] = o->dist[j].range;
  pneu_sweep_options run = o->ro.run;
  run.first = first;
  run.count = m;
  run.chunk = 1;
  run.progress = rs->meter->on ? chunk_progress : NULL;
  run.progress_user = rs;
  st = pneu_sweep_run_samples(rs->p, fr, o->nd, u, rs->n, 1, &run, rs->buf, err);
  rs->done += m;
  return st;
}

/* Every sample, in order: its row to f (may be NULL), into the summaries and the plot's. */
static pneu_status run_study(robust_stream *rs, FILE *f, pneu_error *err) {
  if (f) csv_head(f, rs->o);
  for (size_t first = 0; first < rs->n; first += CHUNK) {
    const size_t m = rs->n - first < CHUNK ? rs->n - first : CHUNK;
    pneu_status st = run_chunk(rs, first, m, err);
    if (st) return st;
    for (size_t k = 0; k < m; ++k) {
      const pneu_sweep_point *pt = &rs->buf[k];
      if (f) csv_row(f, rs->o, pt, first + k);
      pneu_robust_acc_add(rs->acc, pt, first + k);
      if (rs->plot_pts && rs->nplot < PLOT_SAMPLES) {
        rs->plot_pts[rs->nplot] = *pt;
        pneu_robust_acc_add(rs->plot_acc, pt, rs->nplot++);
      }
    }
    if (f && ferror(f)) break; /* the output failed: no more cycles for it */
  }
  return PNEU_OK;
}

typedef struct robust_csv {
  robust_stream *rs;
  const char *path;
} robust_csv;

static pneu_status write_csv(FILE *f, void *ctx, pneu_error *err) {
  const robust_csv *w = ctx;
  pneu_status st = run_study(w->rs, f, err);
  return st ? st : cli_stream_status(f, w->path, err);
}

/* The samples of this MPI rank (cli_run_shared), when there are several ranks. */
typedef struct robust_share {
  const pneu_params *p;
  robust_opts *o;
  size_t n; /* samples in all */
} robust_share;

static pneu_status robust_run_share(void *user, size_t first, size_t count,
                                    pneu_sweep_progress_fn progress, void *progress_user,
                                    pneu_sweep_point *pt, pneu_error *err) {
  robust_share *sh = user;
  robust_opts *o = sh->o;
  o->ro.run.first = first;
  o->ro.run.count = count;
  o->ro.run.progress = progress;
  o->ro.run.progress_user = progress_user;
  return pneu_robust_run(sh->p, o->dist, o->nd, &o->ro, pt, sh->n, err);
}

int cli_robust(int argc, char **argv) {
  robust_opts o = {.ro = pneu_robust_default_options(), .accuracy = 5e-4, .units = -1};
  cli_args a = {.cmd = "robust",
                .help = robust_help,
                .accept = CLI_ARG_QUIET | CLI_ARG_OUTPUT | CLI_ARG_SET | CLI_ARG_PLOT,
                .own = robust_opt,
                .user = &o};
  int rc = cli_parse_args(&a, argc, argv);
  if (rc || a.help_shown) return rc;
  if (!a.config || o.nd == 0) {
    cli_error("robust: need CONFIG and at least one --disturb (try pneudrive robust --help)");
    return CLI_USAGE;
  }
  const size_t n = pneu_robust_count(o.ro.design, o.nd, o.ro.samples);
  if (n > PNEU_ROBUST_HARD_MAX) {
    cli_error("robust: the %s design gives %zu samples; at most %d",
              pneu_robust_design_name(o.ro.design), n, PNEU_ROBUST_HARD_MAX);
    return CLI_FAIL;
  }
  if (n > PNEU_ROBUST_MAX_SAMPLES && !o.ro.force) {
    cli_error("robust: %zu samples; more than %d need --force", n, PNEU_ROBUST_MAX_SAMPLES);
    return CLI_FAIL;
  }
  if ((rc = cli_check_plot(&a))) return rc;
  const char *outs[2] = {a.output, a.plot};
  if ((rc = cli_check_outputs("robust", &a.config, 1, outs, 2))) return rc;
  pneu_params p;
  rc = cli_load(&p, a.config, a.sets, a.nsets);
  if (rc || (rc = cli_resolve_disturb(&p, o.dist, o.nd))) return rc;
  o.units = cli_units_set(o.units, &p);
  o.cu = cli_units_of(o.units, &p);
  pneu_error err;
  robust_stream rs = {.p = &p, .o = &o, .n = n};
  double *design = NULL;
  pneu_sweep_point *gathered = NULL;
  cli_meter meter;
  rs.meter = &meter;
  rs.buf = malloc(CHUNK * sizeof *rs.buf);
  rs.u = malloc(CHUNK * (size_t)o.nd * sizeof *rs.u);
  rs.acc = malloc(sizeof *rs.acc);
  if (a.plot) {
    rs.plot_acc = malloc(sizeof *rs.plot_acc);
    rs.plot_pts = malloc((n < PLOT_SAMPLES ? n : PLOT_SAMPLES) * sizeof *rs.plot_pts);
  }
  pneu_robust_summary *s = malloc(sizeof *s);
  rc = CLI_FAIL;
  if (!rs.buf || !rs.u || !rs.acc || !s || (a.plot && (!rs.plot_acc || !rs.plot_pts))) {
    cli_error("robust: out of memory");
    goto done;
  }
  if (pneu_robust_acc_init(rs.acc, o.nd, o.accuracy, &err) ||
      (a.plot && pneu_robust_acc_init(rs.plot_acc, o.nd, o.accuracy, &err))) {
    cli_error("robust: %s", err.message);
    goto done;
  }
  /* the design is checked before any cycle (a normal without probability on its range) */
  if (o.ro.design == PNEU_DESIGN_LHS) {
    design = malloc(n * (size_t)o.nd * sizeof *design);
    if (!design) {
      cli_error("robust: out of memory for the %zu samples of the lhs design", n);
      goto done;
    }
  }
  if (pneu_robust_design_range(o.dist, o.nd, o.ro.design == PNEU_DESIGN_LHS ? PNEU_DESIGN_SOBOL
                                                                              : o.ro.design,
                               o.ro.samples, o.ro.seed, 0, 1, rs.u, &err) ||
      (design && pneu_robust_design_points(o.dist, o.nd, o.ro.design, o.ro.samples, o.ro.seed,
                                           design, &err))) {
    cli_error("robust: %s", err.message);
    goto done;
  }
  rs.design = design;
  double secs = 0.0;
  if (cli_mpi_size() > 1) { /* every rank runs its share, rank 0 gathers them all */
    gathered = calloc(n, sizeof *gathered);
    if (!gathered) {
      cli_error("out of memory for %zu samples", n);
      goto done;
    }
    robust_share sh = {&p, &o, n};
    rc = cli_run_shared("robust: samples", a.quiet, n, gathered, robust_run_share, &sh, &secs);
    if (rc || cli_mpi_rank() > 0) goto done;
    rs.gathered = gathered;
  }
  cli_meter_start(&meter, "robust: samples", a.quiet || rs.gathered);
  const double t0 = cli_now_s();
  cli_out_begin(); /* the CSV and the plot are committed together, after both are written */
  rc = CLI_OK;
  if (a.output) {
    robust_csv w = {&rs, a.output};
    rc = cli_write_rows(a.output, write_csv, &w, n, a.quiet || o.json);
  } else if (run_study(&rs, NULL, &err)) {
    cli_error("%s", err.message);
    rc = CLI_FAIL;
  }
  cli_meter_clear(&meter);
  if (!rs.gathered) secs = cli_now_s() - t0;
  if (rc == CLI_OK && pneu_robust_acc_summary(rs.acc, s, &err)) {
    cli_error("%s", err.message);
    rc = CLI_FAIL;
  }
  if (a.plot && rc == CLI_OK) {
    pneu_plot_options po;
    char title[512];
    pneu_robust_summary ps;
    cli_plot_check(a.plot, a.plot_size, &po);
    snprintf(title, sizeof title, "pneudrive robust %s%s", cli_file_name(a.config),
             n > rs.nplot ? " (the first 10000 samples)" : "");
    po.title = title;
    if (pneu_robust_acc_summary(rs.plot_acc, &ps, &err) ||
        pneu_plot_robust(rs.plot_pts, rs.nplot, o.dist, o.nd, &ps, a.plot, &po, &err)) {
      cli_error("%s", err.message);
      rc = CLI_FAIL;
    } else if (!a.quiet && !o.json) {
      cli_out_note("  wrote %s (plot)", a.plot);
    }
  }
  if (rc == CLI_OK) {
    const int jobs = pneu_sweep_jobs(o.ro.run.jobs, n);
    if (o.json)
      print_json(&o, rs.acc, s, a.config, jobs, secs);
    else if (!a.quiet)
      print_text(&o, rs.acc, s, a.config, jobs, secs);
  }
  rc = cli_out_end(rc);
done:
  free(rs.buf), free(rs.u), free(rs.acc), free(rs.plot_acc), free(rs.plot_pts);
  free(s), free(design), free(gathered);
  return rc;
}
