/*
 * Identification with NLopt: bounded multi-start BOBYQA on normalised parameters, residuals
 * from cycle features or from a measured trace, and a linearised uncertainty at the optimum.
 * See include/pneudrive/fit.h.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <nlopt.h>

#include "pneudrive/fit.h"
#include "pneudrive/io.h"
#include "fit/features.h"
#include "fit/space.h"
#include "pneudrive/trace.h"

#define ABSENT_RESIDUAL 10.0 /* a target whose stage never happens counts as 10 tolerances off */
#define FAILED_COST 1e6      /* cost of a parameter set whose simulation fails */

typedef struct fit_ctx {
  const pneu_params *base;
  const pneu_fit_free *fr;
  pneu_param_info info[PNEU_FIT_MAX_FREE];
  int n;
  const pneu_fit_target *tg;
  int ntg;
  const pneu_fit_data *data;
  pneu_sim *sim;
  pneu_trace tr;
  pneu_params work;
  double *r;  /* residual vector, m entries */
  size_t m;
  int evals, failures;
  double best;
  double best_u[PNEU_FIT_MAX_FREE];
  pneu_fit_progress_fn progress;
  void *user;
} fit_ctx;

pneu_fit_options pneu_fit_default_options(void) {
  return (pneu_fit_options){.starts = 6, .max_evals = 300, .seed = 1, .xtol = 1e-6};
}

static void to_params(fit_ctx *c, const double *u, pneu_params *p) {
  pneu_space_apply(c->base, c->fr, c->info, c->n, u, p);
}

/* Fill c->r at normalised u; returns 0, or 1 if the simulation failed. */
static int residuals(fit_ctx *c, const double *u) {
  pneu_error err;
  pneu_result res;
  to_params(c, u, &c->work);
  if (pneu_sim_set_params(c->sim, &c->work, &err) || pneu_sim_run(c->sim, &c->tr, &res, &err)) {
    ++c->failures;
    return 1;
  }
  size_t k = 0;
  pneu_report rep; /* one stage analysis per evaluation, shared by all targets */
  const int have_rep = c->ntg > 0 && pneu_report_analyse(&c->tr, NULL, &rep, &err) == PNEU_OK;
  for (int i = 0; i < c->ntg; ++i) {
    double v;
    int present;
    if (pneu_fit_feature_of(c->tg[i].feature, &c->tr, have_rep ? &rep : NULL, &res, &v,
                            &present) ||
        !present || !isfinite(v))
      c->r[k++] = ABSENT_RESIDUAL;
    else
      c->r[k++] = (v - c->tg[i].value) / c->tg[i].tol;
  }
  if (c->data) {
    const pneu_fit_data *d = c->data;
    const double w = 1.0 / sqrt((double)d->n);
    for (int j = 0; j < d->ncols; ++j) {
      for (size_t i = 0; i < d->n; ++i) {
        double mv = pneu_trace_value_at(&c->tr, d->col[j], d->t[i]);
        c->r[k++] = w * (mv - d->v[i * (size_t)d->ncols + (size_t)j]) / d->scale[j];
      }
    }
  }
  return 0;
}

static double cost_of(const fit_ctx *c) {
  double s = 0;
  for (size_t i = 0; i < c->m; ++i) s += c->r[i] * c->r[i];
  return isfinite(s) ? s : FAILED_COST;
}

static double objective(unsigned n, const double *u, double *grad, void *ud) {
  fit_ctx *c = ud;
  (void)grad;
  double f = residuals(c, u) ? FAILED_COST : cost_of(c);
  ++c->evals;
  if (f < c->best) {
    c->best = f;
    memcpy(c->best_u, u, n * sizeof *u);
  }
  if (c->progress) {
    double x[PNEU_FIT_MAX_FREE];
    for (int j = 0; j < c->n; ++j) x[j] = c->fr[j].lo + c->best_u[j] * (c->fr[j].hi - c->fr[j].lo);
    c->progress(c->user, c->evals, f, c->best, x, c->n);
  }
  return f;
}

/* Van der Corput / Halton sequence in base b, shifted by a seed: deterministic spread starts. */
static double halton(unsigned i, unsigned b, unsigned seed) {
  double f = 1, r = 0;
  for (unsigned k = i + seed * 7919u; k > 0; k /= b) {
    f /= b;
    r += f * (double)(k % b);
  }
  return r;
}

/* Solve (JᵀJ) for its inverse's diagonal by Gauss–Jordan; returns 0 on success. */
static int inverse_diagonal(int n, double *A, double *diag) {
  double inv[PNEU_FIT_MAX_FREE * PNEU_FIT_MAX_FREE];
  for (int i = 0; i < n * n; ++i) inv[i] = 0;
  for (int i = 0; i < n; ++i) inv[i * n + i] = 1;
  for (int col = 0; col < n; ++col) {
    int piv = col;
    for (int r = col + 1; r < n; ++r)
      if (fabs(A[r * n + col]) > fabs(A[piv * n + col])) piv = r;
    if (!(fabs(A[piv * n + col]) > 1e-14)) return 1;
    for (int k = 0; k < n; ++k) {
      double t = A[col * n + k];
      A[col * n + k] = A[piv * n + k];
      A[piv * n + k] = t;
      t = inv[col * n + k];
      inv[col * n + k] = inv[piv * n + k];
      inv[piv * n + k] = t;
    }
    const double d = A[col * n + col];
    for (int k = 0; k < n; ++k) A[col * n + k] /= d, inv[col * n + k] /= d;
    for (int r = 0; r < n; ++r) {
      if (r == col) continue;
      const double f = A[r * n + col];
      for (int k = 0; k < n; ++k) A[r * n + k] -= f * A[col * n + k], inv[r * n + k] -= f * inv[col * n + k];
    }
  }
  for (int i = 0; i < n; ++i) diag[i] = inv[i * n + i];
  return 0;
}

/* Sensitivities and 1-σ uncertainties at the optimum from a finite-difference Jacobian. */
static void uncertainty(fit_ctx *c, pneu_fit_result *res) {
  const int n = c->n;
  const size_t m = c->m;
  double *r0 = malloc(m * sizeof *r0), *J = malloc(m * (size_t)n * sizeof *J);
  for (int j = 0; j < n; ++j) res->sigma[j] = NAN, res->sensitivity[j] = NAN;
  if (!r0 || !J || residuals(c, c->best_u)) goto done;
  memcpy(r0, c->r, m * sizeof *r0);
  for (int j = 0; j < n; ++j) {
    double u[PNEU_FIT_MAX_FREE];
    memcpy(u, c->best_u, (size_t)n * sizeof *u);
    double h = 1e-4;
    if (u[j] + h > 1) h = -h;
    u[j] += h;
    if (residuals(c, u)) goto done;
    double s = 0;
    for (size_t i = 0; i < m; ++i) {
      J[i * (size_t)n + (size_t)j] = (c->r[i] - r0[i]) / h;
      s += J[i * (size_t)n + (size_t)j] * J[i * (size_t)n + (size_t)j];
    }
    res->sensitivity[j] = sqrt(s);
  }
  double A[PNEU_FIT_MAX_FREE * PNEU_FIT_MAX_FREE], diag[PNEU_FIT_MAX_FREE];
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b) {
      double s = 0;
      for (size_t i = 0; i < m; ++i) s += J[i * (size_t)n + (size_t)a] * J[i * (size_t)n + (size_t)b];
      A[a * n + b] = s;
    }
  /* targets: residuals are in tolerances, σ² = 1; trace: the variance of the (already
   * 1/sqrt(N)-weighted) residuals the Jacobian was taken on */
  double s2 = 1.0;
  if (c->data && m > (size_t)n) s2 = res->cost / (double)(m - (size_t)n);
  if (inverse_diagonal(n, A, diag) == 0)
    for (int j = 0; j < n; ++j)
      res->sigma[j] = diag[j] >= 0 ? sqrt(s2 * diag[j]) * (c->fr[j].hi - c->fr[j].lo) : NAN;
done:
  free(r0);
  free(J);
}

pneu_status pneu_fit(const pneu_params *base, const pneu_fit_free *fr, int nfree,
                     const pneu_fit_target *tg, int ntg, const pneu_fit_data *data,
                     const pneu_fit_options *opt, pneu_fit_progress_fn progress, void *user,
                     pneu_fit_result *res, pneu_error *err) {
  memset(res, 0, sizeof *res);
  if (nfree < 1 || nfree > PNEU_FIT_MAX_FREE)
    return pneu_error_set(err, PNEU_EINVAL, "fit: %d free parameters, expected 1 to %d", nfree,
                          PNEU_FIT_MAX_FREE);
  if ((ntg > 0) == (data != NULL))
    return pneu_error_set(err, PNEU_EINVAL, "fit: give either targets or a measured trace");
  pneu_fit_options o = opt ? *opt : pneu_fit_default_options();
  if (o.starts < 1) o.starts = 1;
  if (o.max_evals < 10) o.max_evals = 10;
  fit_ctx c = {.base = base, .fr = fr, .n = nfree, .tg = tg, .ntg = ntg, .data = data,
               .best = INFINITY, .progress = progress, .user = user};
  double u0[PNEU_FIT_MAX_FREE];
  pneu_status st0 = pneu_space_resolve(base, fr, nfree, c.info, res->x0, u0, err);
  if (st0) return st0;
  c.m = (size_t)ntg + (data ? data->n * (size_t)data->ncols : 0);
  c.r = malloc(c.m * sizeof *c.r);
  if (!c.r) return pneu_error_set(err, PNEU_ENOMEM, "fit: out of memory");
  pneu_trace_init(&c.tr);
  pneu_status st = pneu_sim_create(&c.sim, base, err);
  if (st) goto out;
  /* the base must simulate: otherwise the problem is ill-posed from the start */
  if (residuals(&c, u0)) {
    st = pneu_error_set(err, PNEU_ESOLVER, "fit: the base parameters do not simulate");
    goto out;
  }
  res->cost0 = cost_of(&c);
  c.failures = 0;

  nlopt_opt nl = nlopt_create(NLOPT_LN_BOBYQA, (unsigned)nfree);
  double lo[PNEU_FIT_MAX_FREE], hi[PNEU_FIT_MAX_FREE];
  for (int j = 0; j < nfree; ++j) lo[j] = 0, hi[j] = 1;
  if (!nl || nlopt_set_lower_bounds(nl, lo) < 0 || nlopt_set_upper_bounds(nl, hi) < 0 ||
      nlopt_set_min_objective(nl, objective, &c) < 0 || nlopt_set_maxeval(nl, o.max_evals) < 0 ||
      nlopt_set_xtol_rel(nl, o.xtol) < 0) {
    if (nl) nlopt_destroy(nl);
    st = pneu_error_set(err, PNEU_EINVAL, "fit: NLopt setup failed");
    goto out;
  }
  double step[PNEU_FIT_MAX_FREE];
  for (int j = 0; j < nfree; ++j) step[j] = 0.1;
  nlopt_set_initial_step(nl, step);
  static const unsigned primes[PNEU_FIT_MAX_FREE] = {2, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37, 41, 43, 47, 53};
  for (int s = 0; s < o.starts; ++s) {
    double u[PNEU_FIT_MAX_FREE], f;
    for (int j = 0; j < nfree; ++j) u[j] = s == 0 ? u0[j] : 0.05 + 0.9 * halton((unsigned)s, primes[j], o.seed);
    (void)nlopt_optimize(nl, u, &f); /* a stop by maxeval or roundoff still leaves a usable best */
  }
  nlopt_destroy(nl);
  res->n = nfree;
  res->cost = c.best;
  res->evals = c.evals;
  res->failures = c.failures;
  to_params(&c, c.best_u, &res->fitted);
  for (int j = 0; j < nfree; ++j) res->x[j] = *(double *)pneu_param_ptr(&res->fitted, &c.info[j]);
  uncertainty(&c, res);
  st = pneu_params_validate(&res->fitted, err);
out:
  pneu_sim_destroy(c.sim);
  pneu_trace_free(&c.tr);
  free(c.r);
  return st;
}
