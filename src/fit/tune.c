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
#include "fit/space.h"

typedef struct tune_ctx {
  const pneu_params *base;
  const pneu_fit_free *fr;
  const pneu_param_info *info[PNEU_FIT_MAX_FREE];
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
} tune_ctx;

pneu_tune_options pneu_tune_default_options(void) {
  return (pneu_tune_options){.accuracy = 5e-4, .starts = 4, .max_evals = 200};
}

static void apply(const tune_ctx *c, const double *u, pneu_params *p) {
  pneu_space_apply(c->base, c->fr, c->info, c->n, u, p);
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
  c->violation = 1.0;
  if (pneu_sim_set_params(c->sim, &c->work, &err) || pneu_sim_run(c->sim, NULL, &r, &err) ||
      !r.stopped)
    return;
  c->t_stop = r.t_stop;
  c->violation = (fabs(r.error) - c->accuracy) / c->accuracy;
  if (c->violation <= 0 && c->t_stop < c->best_t) {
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

/* Cycle time and error of parameters p (NaN if it does not stop). */
static void cycle_of(pneu_sim *sim, const pneu_params *p, double *t, double *e) {
  pneu_error err;
  pneu_result r;
  *t = *e = NAN;
  if (pneu_sim_set_params(sim, p, &err) == PNEU_OK && pneu_sim_run(sim, NULL, &r, &err) == PNEU_OK &&
      r.stopped) {
    *t = r.t_stop;
    *e = r.error;
  }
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
  nlopt_opt nl = nlopt_create(NLOPT_LN_COBYLA, (unsigned)nfree);
  double lo[PNEU_FIT_MAX_FREE], hi[PNEU_FIT_MAX_FREE], step[PNEU_FIT_MAX_FREE];
  for (int j = 0; j < nfree; ++j) lo[j] = 0, hi[j] = 1, step[j] = 0.15;
  if (!nl || nlopt_set_lower_bounds(nl, lo) < 0 || nlopt_set_upper_bounds(nl, hi) < 0 ||
      nlopt_set_min_objective(nl, objective, &c) < 0 ||
      nlopt_add_inequality_constraint(nl, constraint, &c, 1e-3) < 0 ||
      nlopt_set_maxeval(nl, o.max_evals) < 0 || nlopt_set_xtol_abs1(nl, 1e-5) < 0 ||
      nlopt_set_initial_step(nl, step) < 0) {
    if (nl) nlopt_destroy(nl);
    pneu_sim_destroy(c.sim);
    return pneu_error_set(err, PNEU_EINVAL, "tune: NLopt setup failed");
  }
  for (int s = 0; s < o.starts; ++s) {
    double u[PNEU_FIT_MAX_FREE], f;
    for (int j = 0; j < nfree; ++j)
      u[j] = s == 0 ? u0[j] : fmod(u0[j] + 0.618033988749895 * (s * (j + 1)), 1.0);
    (void)nlopt_optimize(nl, u, &f); /* stops by maxeval or tolerance both leave a best */
  }
  nlopt_destroy(nl);
  res->n = nfree;
  res->evals = c.evals;
  res->feasible = isfinite(c.best_t);
  const double *ub = res->feasible ? c.best_u : u0;
  apply(&c, ub, &res->tuned);
  for (int j = 0; j < nfree; ++j) res->x[j] = *(double *)pneu_param_ptr(&res->tuned, c.info[j]);
  cycle_of(c.sim, &res->tuned, &res->t_stop, &res->error);
  pneu_sim_destroy(c.sim);
  return pneu_params_validate(&res->tuned, err);
}
