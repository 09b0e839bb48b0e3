/*
 * Tuning switching points for the shortest cycle at the required accuracy (NLopt COBYLA):
 *   minimise t_stop(u)  subject to  |x_stop(u) - x_target| - ΔL_max <= 0,  u in [0, 1]^n
 * with u the free parameters normalised between their bounds. A parameter set that fails
 * validation, fails to simulate or never comes to rest is given t_end + 1 s and a violated
 * constraint, so the optimiser walks away from it. See include/pneudrive/fit.h.
 */
#include <math.h>
#include <string.h>

#include <nlopt.h>

#include "pneudrive/fit.h"
#include "pneudrive/robust.h"
#include "fit/sobol.h"
#include "fit/space.h"

#include <stdlib.h>

/* Robust tuning: every evaluation runs the same samples of the disturbances (pneu_tune_robust). */
typedef struct robust_eval {
  const pneu_disturbance *dist;
  int nd;
  pneu_fit_free fr[PNEU_FIT_MAX_FREE]; /* the disturbances' ranges */
  const double *u;                     /* the design, n x nd */
  size_t n;
  double quantile; /* 1: the worst case */
  pneu_sweep_options run;
  pneu_sweep_point *pts;
  double *t;       /* n scratch */
  double *g;       /* 2n: the last evaluation's constraints e_i - DL, -e_i - DL (scaled by DL) */
  double accuracy;
  double *tol;     /* 2n constraint tolerances */
} robust_eval;

typedef struct tune_ctx {
  const pneu_params *base;
  const pneu_fit_free *fr;
  pneu_param_info info[PNEU_FIT_MAX_FREE];
  int n;
  double accuracy;
  pneu_sim *sim;
  pneu_params work;
  /* the last evaluation, shared by objective and constraint */
  double last_u[PNEU_FIT_MAX_FREE];
  int have_last;
  double t_stop, violation;
  int evals;
  double best_t;
  double best_u[PNEU_FIT_MAX_FREE];
  pneu_fit_progress_fn progress;
  void *user;
  robust_eval *rob; /* NULL: the nominal drive only */
} tune_ctx;

pneu_tune_options pneu_tune_default_options(void) {
  return (pneu_tune_options){.accuracy = 5e-4, .starts = 4, .max_evals = 200};
}

/* The violation of a cycle at rest whose valves were not final at the stop (the trapezoid's
 * supply still open: its close point x_close lies beyond the rest position): more than any
 * accuracy miss held over the dwell, and growing with how far C lies beyond the rest, so that
 * the search is led back to closing before the stop rather than left on a plateau. */
static double open_violation(const pneu_params *p, const pneu_result *r, double accuracy) {
  return 1.0 + fmax(0.0, p->control.x_close - r->x_stop) / accuracy;
}

static void apply(const tune_ctx *c, const double *u, pneu_params *p) {
  pneu_space_apply(c->base, c->fr, c->info, c->n, u, p);
}

/* The robust objective of parameters p: the worst (or the quantile's) cycle time over the
 * samples, and the largest |error|; 1 if a sample failed or did not come to rest. */
static int robust_objective(robust_eval *r, const pneu_params *p, double *t, double *e) {
  pneu_error err;
  if (pneu_sweep_run_samples(p, r->fr, r->nd, r->u, r->n, 1, &r->run, r->pts, &err)) return 1;
  *e = 0.0;
  int bad = 0;
  for (size_t i = 0; i < r->n; ++i) {
    const pneu_sweep_point *pt = &r->pts[i];
    if (pt->status || !pt->res.stopped) { /* worse than any error (see evaluate) */
      r->g[2 * i] = r->g[2 * i + 1] = 100.0;
      bad = 1;
      continue;
    }
    if (!pt->res.valves_final) { /* at rest with the supply open: no dwell proves it stays */
      r->g[2 * i] = r->g[2 * i + 1] = open_violation(p, &pt->res, r->accuracy);
      bad = 1;
      continue;
    }
    r->t[i] = pt->res.t_stop;
    const double ei = pt->res.error_held; /* the worst over the dwell, valves final */
    *e = fmax(*e, fabs(ei));
    r->g[2 * i] = (ei - r->accuracy) / r->accuracy;
    r->g[2 * i + 1] = (-ei - r->accuracy) / r->accuracy;
  }
  if (bad) return 1;
  pneu_robust_stats st;
  pneu_robust_stats_of(r->t, r->n, NULL, &st);
  if (r->quantile >= 1.0) {
    *t = st.max;
  } else {
    double *w = malloc(r->n * sizeof *w);
    if (!w) return 1;
    pneu_robust_stats_of(r->t, r->n, w, &st); /* leaves w sorted */
    *t = pneu_robust_quantile(w, r->n, r->quantile);
    free(w);
  }
  return 0;
}

static void evaluate(tune_ctx *c, const double *u) {
  if (c->have_last && memcmp(u, c->last_u, (size_t)c->n * sizeof *u) == 0) return;
  memcpy(c->last_u, u, (size_t)c->n * sizeof *u);
  c->have_last = 1;
  ++c->evals;
  apply(c, u, &c->work);
  pneu_error err;
  pneu_result r;
  c->t_stop = c->base->sim.t_end + 1.0;
  c->violation = 100.0; /* worse than any miss of the band (a miss of 15 bands is 15) */
  if (c->rob) {
    double t, e;
    /* a sample that fails or never rests: worse than any error (else the search would
     * prefer drives that do not arrive to drives that arrive a few mm off) */
    if (robust_objective(c->rob, &c->work, &t, &e)) {
      c->violation = 100.0;
      return;
    }
    c->t_stop = t;
    c->violation = (e - c->accuracy) / c->accuracy;
  } else {
    if (pneu_sim_set_params(c->sim, &c->work, &err) || pneu_sim_run(c->sim, NULL, &r, &err) ||
        !r.stopped)
      return;
    c->t_stop = r.t_stop;
    /* the worst error over the dwell; at rest with the supply open: worse than any error */
    c->violation = r.valves_final ? (fabs(r.error_held) - c->accuracy) / c->accuracy
                                  : open_violation(&c->work, &r, c->accuracy);
  }
  /* robust: feasible to the constraints' tolerance, as COBYLA accepts them (1e-3 DL) */
  if (c->violation <= (c->rob ? 1e-3 : 0.0) && c->t_stop < c->best_t) {
    c->best_t = c->t_stop;
    memcpy(c->best_u, u, (size_t)c->n * sizeof *u);
  }
  if (c->progress) {
    double x[PNEU_FIT_MAX_FREE];
    for (int j = 0; j < c->n; ++j) x[j] = c->fr[j].lo + u[j] * (c->fr[j].hi - c->fr[j].lo);
    c->progress(c->user, c->evals, c->t_stop, c->best_t, x, c->n);
  }
}

static double objective(unsigned n, const double *u, double *grad, void *ud) {
  (void)n;
  (void)grad;
  tune_ctx *c = ud;
  evaluate(c, u);
  return c->t_stop;
}

static double constraint(unsigned n, const double *u, double *grad, void *ud) {
  (void)n;
  (void)grad;
  tune_ctx *c = ud;
  evaluate(c, u);
  return c->violation;
}

/* Robust: one constraint per sample and side, |e_i| <= DL as e_i - DL <= 0 and -e_i - DL <= 0
 * (each smooth in the switching points, unlike their maximum). */
static void mconstraint(unsigned m, double *result, unsigned n, const double *u, double *grad,
                        void *ud) {
  (void)n;
  (void)grad;
  tune_ctx *c = ud;
  evaluate(c, u);
  memcpy(result, c->rob->g, m * sizeof *result);
}

/* Cycle time and error of parameters p (NaN if it does not stop). */
static void cycle_of(pneu_sim *sim, const pneu_params *p, double *t, double *e) {
  pneu_error err;
  pneu_result r;
  *t = *e = NAN;
  if (pneu_sim_set_params(sim, p, &err) == PNEU_OK && pneu_sim_run(sim, NULL, &r, &err) == PNEU_OK &&
      r.stopped) {
    *t = r.t_stop;
    *e = pneu_result_held_error(&r); /* NaN: the valves not final at the stop */
  }
}

/* The search of pneu_tune and pneu_tune_robust: COBYLA from o->starts starts in c's space;
 * the result's x, tuned and feasibility (its cycle values are the caller's). */
static pneu_status tune_search(tune_ctx *c, const pneu_tune_options *o, const double *u0,
                               pneu_tune_result *res, pneu_error *err) {
  const int nfree = c->n;
  nlopt_opt nl = nlopt_create(NLOPT_LN_COBYLA, (unsigned)nfree);
  double lo[PNEU_FIT_MAX_FREE], hi[PNEU_FIT_MAX_FREE], step[PNEU_FIT_MAX_FREE];
  for (int j = 0; j < nfree; ++j) lo[j] = 0, hi[j] = 1, step[j] = 0.15;
  if (!nl || nlopt_set_lower_bounds(nl, lo) < 0 || nlopt_set_upper_bounds(nl, hi) < 0 ||
      nlopt_set_min_objective(nl, objective, c) < 0 ||
      (c->rob ? nlopt_add_inequality_mconstraint(nl, (unsigned)(2 * c->rob->n), mconstraint, c,
                                                  c->rob->tol) < 0
              : nlopt_add_inequality_constraint(nl, constraint, c, 1e-3) < 0) ||
      nlopt_set_maxeval(nl, o->max_evals) < 0 || nlopt_set_xtol_abs1(nl, 1e-5) < 0 ||
      nlopt_set_initial_step(nl, step) < 0) {
    if (nl) nlopt_destroy(nl);
    return pneu_error_set(err, PNEU_EINVAL, "tune: NLopt setup failed");
  }
  /* robust: the feasible region is narrow (every sample within the accuracy); a scan of
   * PRESCAN Sobol' points of the free space gives the starts, best first (feasible by cycle
   * time, then by violation), then the given point */
  enum { PRESCAN = 16 };
  double scan_u[PRESCAN][PNEU_FIT_MAX_FREE], scan_key[PRESCAN];
  int order[PRESCAN], nscan = 0;
  pneu_sobol sob;
  if (c->rob && nfree <= PNEU_SOBOL_MAX_DIM && pneu_sobol_init(&sob, nfree) == 0) {
    for (int k = 0; k < PRESCAN; ++k) {
      pneu_sobol_point(&sob, (uint32_t)k + 1, NULL, scan_u[k]); /* point 0 is a corner */
      evaluate(c, scan_u[k]);
      scan_key[k] = c->violation <= 0 ? c->t_stop - 1e6 : c->violation;
      order[k] = k;
    }
    nscan = PRESCAN;
    for (int a = 1; a < nscan; ++a) /* insertion sort of the scan by key */
      for (int b = a; b > 0 && scan_key[order[b]] < scan_key[order[b - 1]]; --b) {
        const int t = order[b];
        order[b] = order[b - 1];
        order[b - 1] = t;
      }
  }
  for (int s = 0; s < o->starts; ++s) {
    double u[PNEU_FIT_MAX_FREE], f;
    for (int j = 0; j < nfree; ++j) {
      if (nscan && s == 1)
        u[j] = u0[j];
      else if (nscan && s < nscan + 1)
        u[j] = scan_u[order[s == 0 ? 0 : s - 1]][j];
      else
        u[j] = s == 0 ? u0[j] : fmod(u0[j] + 0.618033988749895 * (s * (j + 1)), 1.0);
    }
    (void)nlopt_optimize(nl, u, &f); /* stops by maxeval or tolerance both leave a best */
  }
  nlopt_destroy(nl);
  res->n = nfree;
  res->evals = c->evals;
  res->feasible = isfinite(c->best_t);
  const double *ub = res->feasible ? c->best_u : u0;
  apply(c, ub, &res->tuned);
  for (int j = 0; j < nfree; ++j) res->x[j] = *(double *)pneu_param_ptr(&res->tuned, &c->info[j]);
  return PNEU_OK;
}

pneu_status pneu_tune(const pneu_params *base, const pneu_fit_free *fr, int nfree,
                      const pneu_tune_options *opt, pneu_fit_progress_fn progress, void *user,
                      pneu_tune_result *res, pneu_error *err) {
  memset(res, 0, sizeof *res);
  pneu_tune_options o = opt ? *opt : pneu_tune_default_options();
  if (nfree < 1 || nfree > PNEU_FIT_MAX_FREE)
    return pneu_error_set(err, PNEU_EINVAL, "tune: %d free parameters, expected 1 to %d", nfree,
                          PNEU_FIT_MAX_FREE);
  if (!(o.accuracy > 0))
    return pneu_error_set(err, PNEU_ERANGE, "tune: accuracy %g m must be > 0", o.accuracy);
  if (o.starts < 1) o.starts = 1;
  if (o.max_evals < 10) o.max_evals = 10;
  tune_ctx c = {.base = base, .fr = fr, .n = nfree, .accuracy = o.accuracy, .best_t = INFINITY,
                .progress = progress, .user = user};
  double u0[PNEU_FIT_MAX_FREE];
  pneu_status st = pneu_space_resolve(base, fr, nfree, c.info, res->x0, u0, err);
  if (st) return st;
  st = pneu_sim_create(&c.sim, base, err);
  if (st) return st;
  cycle_of(c.sim, base, &res->t_stop0, &res->error0);
  st = tune_search(&c, &o, u0, res, err);
  if (st) {
    pneu_sim_destroy(c.sim);
    return st;
  }
  cycle_of(c.sim, &res->tuned, &res->t_stop, &res->error);
  pneu_sim_destroy(c.sim);
  return pneu_params_validate(&res->tuned, err);
}

pneu_robust_tune_options pneu_robust_tune_default_options(void) {
  return (pneu_robust_tune_options){.tune = pneu_tune_default_options(), .dist = NULL, .nd = 0,
                                    .design = PNEU_DESIGN_SOBOL, .samples = 64, .seed = 1,
                                    .quantile = 1.0, .jobs = 0};
}

pneu_status pneu_tune_robust(const pneu_params *base, const pneu_fit_free *fr, int nfree,
                             const pneu_robust_tune_options *opt, pneu_fit_progress_fn progress,
                             void *user, pneu_tune_result *res, pneu_sweep_point *before,
                             pneu_sweep_point *after, pneu_error *err) {
  memset(res, 0, sizeof *res);
  pneu_robust_tune_options o = opt ? *opt : pneu_robust_tune_default_options();
  if (nfree < 1 || nfree > PNEU_FIT_MAX_FREE)
    return pneu_error_set(err, PNEU_EINVAL, "tune: %d free parameters, expected 1 to %d", nfree,
                          PNEU_FIT_MAX_FREE);
  if (!(o.tune.accuracy > 0))
    return pneu_error_set(err, PNEU_ERANGE, "tune: accuracy %g m must be > 0", o.tune.accuracy);
  if (!(o.quantile > 0 && o.quantile <= 1))
    return pneu_error_set(err, PNEU_ERANGE, "tune: quantile %g must be in (0, 1]", o.quantile);
  if (o.tune.starts < 1) o.tune.starts = 1;
  if (o.tune.max_evals < 10) o.tune.max_evals = 10;
  for (int j = 0; j < o.nd; ++j)
    for (int k = 0; k < nfree; ++k)
      if (strcmp(o.dist[j].range.key, fr[k].key) == 0)
        return pneu_error_set(err, PNEU_EKEY, "tune: %s is both tuned and disturbed", fr[k].key);
  const size_t n = pneu_robust_count(o.design, o.nd, o.samples);
  if (n == 0 || n > PNEU_ROBUST_MAX_SAMPLES)
    return pneu_error_set(err, PNEU_ELIMIT, "tune: %zu samples per evaluation; 1 to %d", n,
                          PNEU_ROBUST_MAX_SAMPLES);
  robust_eval rob = {.dist = o.dist, .nd = o.nd, .n = n, .quantile = o.quantile,
                     .run = pneu_sweep_default_options()};
  rob.run.jobs = o.jobs;
  for (int j = 0; j < o.nd; ++j) rob.fr[j] = o.dist[j].range;
  double *u = malloc(n * (size_t)(o.nd > 0 ? o.nd : 1) * sizeof *u);
  rob.pts = calloc(n, sizeof *rob.pts);
  rob.t = malloc(n * sizeof *rob.t);
  rob.g = malloc(2 * n * sizeof *rob.g);
  rob.tol = malloc(2 * n * sizeof *rob.tol);
  rob.accuracy = o.tune.accuracy;
  for (size_t i = 0; rob.tol && i < 2 * n; ++i) rob.tol[i] = 1e-3;
  pneu_status st = PNEU_OK;
  if (!u || !rob.pts || !rob.t || !rob.g || !rob.tol)
    st = pneu_error_set(err, PNEU_ENOMEM, "tune: out of memory for %zu samples", n);
  if (!st) st = pneu_robust_design_points(o.dist, o.nd, o.design, o.samples, o.seed, u, err);
  rob.u = u;
  tune_ctx c = {.base = base, .fr = fr, .n = nfree, .accuracy = o.tune.accuracy,
                .best_t = INFINITY, .progress = progress, .user = user, .rob = &rob};
  double u0[PNEU_FIT_MAX_FREE];
  if (!st) st = pneu_space_resolve(base, fr, nfree, c.info, res->x0, u0, err);
  if (!st) st = pneu_params_validate(base, err);
  double t, e;
  if (!st) {
    res->t_stop0 = res->error0 = NAN;
    if (robust_objective(&rob, base, &t, &e) == 0) res->t_stop0 = t, res->error0 = e;
    if (before) memcpy(before, rob.pts, n * sizeof *before);
    st = tune_search(&c, &o.tune, u0, res, err);
  }
  if (!st) {
    res->t_stop = res->error = NAN;
    if (robust_objective(&rob, &res->tuned, &t, &e) == 0) res->t_stop = t, res->error = e;
    if (after) memcpy(after, rob.pts, n * sizeof *after);
    res->feasible = res->feasible && isfinite(res->error) && res->error <= o.tune.accuracy * (1 + 1e-3);
    st = pneu_params_validate(&res->tuned, err);
  }
  free(u);
  free(rob.pts);
  free(rob.t);
  free(rob.g);
  free(rob.tol);
  return st;
}
