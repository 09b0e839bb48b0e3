/*
 * The time-optimal command of the full model by a direct method (issue 25 item 3; pneu_optimal
 * with method direct, include/pneudrive/fit.h; docs/optimal.md §4).
 *
 * The control is the spool rate of the proportional Р2 (control.strategy rate, propvalve.c):
 * the stepper's mean motion as a fraction s of its maximum rate r, the spool stopping at ±1.
 * (The command of strategy profile is rounded to whole steps, so a cycle is piecewise constant
 * in its values and has no gradient; the rate is continuous, and a bang-bang command of ±1 is
 * the rate ±1 exactly, the spool being at its stop whenever the command is.) Parametrisation:
 * s = +1 from A to t0, then N intervals of free lengths h_k with rates s_k, then the
 * brake D with u = 0 at t_D = t0 + T_g (or at v = 0 after the last interval if that comes
 * first). Variables z = (t0/τ, T_g/τ, s_1..s_N), τ = 10 ms.
 *
 * Single shooting: each evaluation is one full nonlinear run of the model with its events
 * located; the NLP is NLopt's SLSQP: minimise t_stop subject to |error_held| <= 0.9·ΔL (the
 * worst x - X over the dwell, valves final, as every other search here). Gradients by forward
 * differences (steps 1e-4 s in the times, 1e-2 in the rates, taken inwards at a bound); their
 * accuracy is checked at the solution against central differences (grad_fd, grad_cd).
 *
 * Refinement: N = 2 starts from the best multi-switch command found (or the one-switch AFE),
 * mapped on the grid (the mean rate over each interval); each level doubles N by splitting every
 * interval in two (the same command exactly, so a level can only improve on the one before),
 * until the time changes by at most 1 ms between levels or N reaches PNEU_OCP_NMAX. The last
 * level is solved again from a second start (the one-switch AFE on the same grid); the two
 * times are reported. At the solution the Lagrangian L = t_stop + μ·error_held (μ from the
 * gradients, least squares) is differentiated with respect to the rate on PNEU_OCP_SIGMA short
 * sub-intervals of the grid by central differences: ∂L/∂s over [τ, τ + ε], divided by ε, is the
 * mean of the switching function σ = ∂H/∂s over it (the adjoint identity of a direct method's
 * gradient); measured by runs, not by integrating the costate backwards.
 */
#include <math.h>
#include <string.h>

#include <nlopt.h>

#include "fit/ocp_direct.h"

enum { NV = 2 * PNEU_OCP_NMAX + 1 };

static const double TAU = 0.01;     /* [s] scale of the time variables */
static const double D_TIME = 0.01;  /* forward-difference step of a time variable (×TAU) */
static const double D_RATE = 0.01;  /* ... of a rate */

typedef struct ocp_ctx {
  pneu_sim *sim;
  pneu_params q;
  int N;
  double X, band, t_pen;
  int *cycles;
  double lo[NV], hi[NV];
  /* the last evaluation (value and, if have_grad, the forward-difference gradients) */
  double zc[NV];
  int have, have_grad;
  double f, c[2], gf[NV], gc[2][NV];
  double best_t, best_z[NV];
} ocp_ctx;

/* z = (t0, h_1..h_N) / TAU, then s_1..s_N: variable j is a time if j <= N. */
static int nvar(int N) { return 2 * N + 1; }
static int is_time(int N, int j) { return j <= N; }

static void ocp_apply(const double *z, int N, pneu_params *q) {
  pneu_table *pr = &q->control.profile;
  double t = z[0] * TAU;
  q->control.strategy = PNEU_STRATEGY_RATE;
  pr->n = N + 1;
  pr->x[0] = 0.0;
  pr->y[0] = 1.0;
  for (int k = 0; k < N; ++k) {
    pr->x[k + 1] = t;
    pr->y[k + 1] = z[1 + N + k];
    t += z[1 + k] * TAU;
  }
  q->control.t_brake = t;
}

/* One run at z: the time at rest and the held error; 0 if it fails, never rests positioned
 * with its valves final (the caller penalises). */
static int ocp_run(ocp_ctx *c, const double *z, double *t, double *e) {
  pneu_error err;
  pneu_result r;
  ocp_apply(z, c->N, &c->q);
  ++*c->cycles;
  if (pneu_sim_set_params(c->sim, &c->q, &err) || pneu_sim_run(c->sim, NULL, &r, &err)) return 0;
  *e = pneu_result_held_error(&r);
  *t = r.t_stop;
  return r.stopped && isfinite(*e) && isfinite(*t);
}

static void ocp_values(const ocp_ctx *c, int ok, double t, double e, double *f, double *c0,
                       double *c1) {
  if (!ok) {
    *f = c->t_pen / TAU;
    *c0 = *c1 = 1.0;
    return;
  }
  *f = t / TAU;
  *c0 = (e - c->band) / c->band;
  *c1 = (-c->band - e) / c->band;
}

static double fd_step(const ocp_ctx *c, const double *z, int j) {
  const double d = is_time(c->N, j) ? D_TIME : D_RATE;
  return z[j] + d <= c->hi[j] ? d : -d;
}

static void ocp_eval(ocp_ctx *c, const double *z, int grad) {
  const int n = nvar(c->N);
  const size_t bytes = (size_t)n * sizeof *z;
  const int same = c->have && memcmp(z, c->zc, bytes) == 0;
  if (same && (!grad || c->have_grad)) return;
  if (!same) {
    memcpy(c->zc, z, bytes);
    c->have = 1;
    c->have_grad = 0;
    double t = NAN, e = NAN;
    const int ok = ocp_run(c, z, &t, &e);
    ocp_values(c, ok, t, e, &c->f, &c->c[0], &c->c[1]);
    if (ok && c->c[0] <= 0 && c->c[1] <= 0 && t < c->best_t) {
      c->best_t = t;
      memcpy(c->best_z, z, bytes);
    }
  }
  if (!grad) return;
  double zp[NV];
  memcpy(zp, z, bytes);
  for (int j = 0; j < n; ++j) {
    const double d = fd_step(c, z, j);
    zp[j] = z[j] + d;
    double t = NAN, e = NAN, f, c0, c1;
    const int ok = ocp_run(c, zp, &t, &e);
    ocp_values(c, ok, t, e, &f, &c0, &c1);
    zp[j] = z[j];
    c->gf[j] = (f - c->f) / d;
    c->gc[0][j] = (c0 - c->c[0]) / d;
    c->gc[1][j] = (c1 - c->c[1]) / d;
  }
  c->have_grad = 1;
}

static double ocp_obj(unsigned n, const double *z, double *grad, void *ud) {
  ocp_ctx *c = ud;
  ocp_eval(c, z, grad != NULL);
  if (grad) memcpy(grad, c->gf, n * sizeof *grad);
  return c->f;
}
static double ocp_con(ocp_ctx *c, int k, unsigned n, const double *z, double *grad) {
  ocp_eval(c, z, grad != NULL);
  if (grad) memcpy(grad, c->gc[k], n * sizeof *grad);
  return c->c[k];
}
static double ocp_hi(unsigned n, const double *z, double *grad, void *ud) {
  return ocp_con(ud, 0, n, z, grad);
}
static double ocp_lo(unsigned n, const double *z, double *grad, void *ud) {
  return ocp_con(ud, 1, n, z, grad);
}

/* The bang-bang command (+1 from 0, -1 from ts[0], +1 from ts[1], ...; the brake at tb) as
 * the rates ±1 on N = ns intervals: the same command exactly (the spool at its stop whenever the
 * command is, it moves at the maximum rate either way). */
static void map_bang(const double *ts, int ns, double tb, double *z) {
  z[0] = ts[0] / TAU;
  for (int k = 0; k < ns; ++k) {
    z[1 + k] = fmax((k + 1 < ns ? ts[k + 1] : tb) - ts[k], 1e-6) / TAU;
    z[1 + ns + k] = k % 2 ? 1.0 : -1.0;
  }
}

static void set_bounds(ocp_ctx *c, double T1) {
  const int N = c->N;
  c->lo[0] = 1e-3 / TAU, c->hi[0] = T1 / TAU;
  for (int k = 0; k < N; ++k) {
    c->lo[1 + k] = 1e-6 / TAU, c->hi[1 + k] = 0.2 / TAU;
    c->lo[1 + N + k] = -1.0, c->hi[1 + N + k] = 1.0;
  }
}

/* SLSQP from z (clamped into the bounds); the best feasible point seen is c->best_*, z on
 * return (z as given if none was feasible). */
static pneu_status solve_level(ocp_ctx *c, double *z, int maxeval, pneu_error *err) {
  const unsigned n = (unsigned)nvar(c->N);
  for (unsigned j = 0; j < n; ++j) z[j] = fmin(fmax(z[j], c->lo[j]), c->hi[j]);
  c->have = c->have_grad = 0;
  c->best_t = INFINITY;
  nlopt_opt nl = nlopt_create(NLOPT_LD_SLSQP, n);
  if (!nl || nlopt_set_lower_bounds(nl, c->lo) < 0 || nlopt_set_upper_bounds(nl, c->hi) < 0 ||
      nlopt_set_min_objective(nl, ocp_obj, c) < 0 ||
      nlopt_add_inequality_constraint(nl, ocp_hi, c, 1e-4) < 0 ||
      nlopt_add_inequality_constraint(nl, ocp_lo, c, 1e-4) < 0 ||
      nlopt_set_maxeval(nl, maxeval) < 0 || nlopt_set_ftol_abs(nl, 1e-6) < 0 ||
      nlopt_set_xtol_abs1(nl, 1e-6) < 0) {
    if (nl) nlopt_destroy(nl);
    return pneu_error_set(err, PNEU_EINVAL, "optimal --method direct: NLopt setup failed");
  }
  double f;
  (void)nlopt_optimize(nl, z, &f); /* maxeval or a tolerance: both leave the best seen */
  nlopt_destroy(nl);
  if (isfinite(c->best_t)) memcpy(z, c->best_z, n * sizeof *z);
  return PNEU_OK;
}

/* Forward and central differences of t_stop at z (the test of the gradients' accuracy): the
 * forward ones as the search takes them, the central ones with the same step on both sides
 * (a variable at a bound: about the point half a step inside, both sides within the bounds). */
static void grad_check(ocp_ctx *c, const double *z, pneu_optimal_direct *d) {
  const int n = nvar(c->N);
  double zp[NV], t0, e0, tf, tp, tm, e;
  d->grad_n = 0;
  d->grad_err = NAN;
  if (!ocp_run(c, z, &t0, &e0)) return;
  memcpy(zp, z, (size_t)n * sizeof *z);
  double num = 0.0, den = 0.0;
  for (int j = 0; j < n; ++j) {
    const double s = fd_step(c, z, j), h = fabs(s), unit = is_time(c->N, j) ? TAU : 1.0;
    double a = z[j] - h, b = z[j] + h;
    if (a < c->lo[j]) a = z[j], b = z[j] + h;
    if (b > c->hi[j]) a = z[j] - h, b = z[j];
    zp[j] = z[j] + s;
    int ok = ocp_run(c, zp, &tf, &e);
    zp[j] = b;
    ok = ocp_run(c, zp, &tp, &e) && ok;
    zp[j] = a;
    ok = ocp_run(c, zp, &tm, &e) && ok;
    zp[j] = z[j];
    if (!ok) return;
    d->grad_fd[j] = (tf - t0) / (s * unit);
    d->grad_cd[j] = (tp - tm) / ((b - a) * unit);
    num += (d->grad_fd[j] - d->grad_cd[j]) * (d->grad_fd[j] - d->grad_cd[j]);
    den += d->grad_cd[j] * d->grad_cd[j];
  }
  d->grad_n = n;
  d->grad_err = den > 0 ? sqrt(num / den) : NAN;
}

/* The rate in force at t in the table (the last point at or before t). */
static double rate_at(const pneu_table *in, double t) {
  double s = in->y[0];
  for (int p = 0; p < in->n; ++p)
    if (in->x[p] <= t + 1e-12) s = in->y[p];
  return s;
}

/* The rate table `in` with every rate on [a, b) moved by ds (clamped to [-1, 1]); tb: the
 * brake time, where the table ends. *moved: ∫ of the change over [a, b). 0 if the table would
 * not fit. */
static int with_piece(const pneu_table *in, double a, double b, double ds, double tb,
                      pneu_table *out, double *moved) {
  const double tol = 1e-12;
  int m = 0, at_b = 0;
  double sb = rate_at(in, b), t = a, s = rate_at(in, a);
  *moved = 0.0;
#define PUSH(X, Y)                                   \
  do {                                               \
    if (m == PNEU_TABLE_MAX) return 0;               \
    out->x[m] = (X), out->y[m++] = (Y);              \
  } while (0)
  for (int p = 0; p < in->n && in->x[p] < a - tol; ++p) PUSH(in->x[p], in->y[p]);
  PUSH(a, fmin(1.0, fmax(-1.0, s + ds)));
  for (int p = 0; p < in->n; ++p) {
    if (fabs(in->x[p] - b) <= tol) at_b = 1;
    if (in->x[p] > a + tol && in->x[p] < b - tol) {
      *moved += (out->y[m - 1] - s) * (in->x[p] - t);
      t = in->x[p], s = in->y[p];
      PUSH(in->x[p], fmin(1.0, fmax(-1.0, s + ds)));
    }
  }
  *moved += (out->y[m - 1] - s) * (b - t);
  if (!at_b && b < tb - tol) PUSH(b, sb);
  for (int p = 0; p < in->n; ++p)
    if (in->x[p] >= b - tol) PUSH(in->x[p], in->y[p]);
#undef PUSH
  out->n = m;
  return 1;
}

/* The switching function at the solution: ∂L/∂s over PNEU_OCP_SIGMA sub-intervals of
 * [t0, t_brake], L = t_stop + μ·error_held, by central differences of the rate there (inside
 * [-1, 1]). */
static void switching(ocp_ctx *c, const double *z, pneu_optimal_direct *d) {
  const int N = c->N;
  pneu_params q = c->q;
  ocp_apply(z, N, &q);
  const pneu_table base = q.control.profile;
  const double t0 = z[0] * TAU, tb = q.control.t_brake, eps = (tb - t0) / PNEU_OCP_SIGMA;
  const double ds = 0.05;
  d->sigma_n = 0;
  d->sigma_eps = eps;
  /* μ: ∇t + μ∇e = 0 on the time variables (least squares), from the forward differences
   * (scaled: gf = ∂t/∂z / TAU, gc[1] = -∂e/∂z / band) */
  ocp_eval(c, z, 1);
  double num = 0.0, den = 0.0;
  for (int j = 0; j <= N; ++j) {
    const double gt = c->gf[j] * TAU, ge = -c->gc[1][j] * c->band;
    num += gt * ge, den += ge * ge;
  }
  d->mu = den > 0 ? -num / den : 0.0;
  for (int i = 0; i < PNEU_OCP_SIGMA; ++i) {
    const double a = t0 + i * eps, b = i + 1 == PNEU_OCP_SIGMA ? tb : a + eps;
    double L[2], mv[2];
    int ok = 1;
    for (int side = 0; side < 2 && ok; ++side) {
      ok = with_piece(&base, a, b, side ? -ds : ds, tb, &q.control.profile, &mv[side]);
      if (!ok) break;
      pneu_error err;
      pneu_result r;
      ++*c->cycles;
      ok = !pneu_sim_set_params(c->sim, &q, &err) && !pneu_sim_run(c->sim, NULL, &r, &err) &&
           r.stopped && isfinite(pneu_result_held_error(&r));
      if (ok) L[side] = r.t_stop + d->mu * pneu_result_held_error(&r);
    }
    if (!ok || !(mv[0] - mv[1] > 0)) continue;
    const int j = d->sigma_n++;
    d->sigma_t[j] = 0.5 * (a + b);
    d->sigma_rate[j] = rate_at(&base, 0.5 * (a + b));
    d->sigma[j] = (L[0] - L[1]) / (mv[0] - mv[1]);
  }
}

static void fill_direct(pneu_optimal_direct *d, const double *z, int N) {
  d->n = N;
  d->t0 = z[0] * TAU;
  d->t_grid = 0.0;
  for (int k = 0; k < N; ++k) {
    d->h[k] = z[1 + k] * TAU;
    d->t_grid += d->h[k];
    d->rate[k] = z[1 + N + k];
  }
  d->t_brake = d->t0 + d->t_grid;
}

/* Each interval split in two halves of its rate: the same command on 2N intervals. */
static void split(const double *z, int N, double *zn) {
  zn[0] = z[0];
  for (int k = 0; k < N; ++k) {
    zn[1 + 2 * k] = zn[2 + 2 * k] = 0.5 * z[1 + k];
    zn[1 + 2 * N + 2 * k] = zn[2 + 2 * N + 2 * k] = z[1 + N + k];
  }
}

pneu_status pneu_optimal_direct_search(pneu_optimal_result *res, pneu_error *err) {
  pneu_optimal_direct *d = &res->direct;
  memset(d, 0, sizeof *d);
  const double X = res->target, dl = res->accuracy;
  ocp_ctx c = {.X = X, .band = 0.9 * dl, .cycles = &d->cycles};
  c.q = res->afe.params;
  c.q.control.strategy = PNEU_STRATEGY_RATE;
  c.t_pen = c.q.sim.t_end + 1.0;
  const double T1 = res->afe.t_stop;
  /* the first start: the best bang-bang command found, exactly */
  const int use_multi = res->switches > 1 && res->multi.feasible &&
                        res->multi.t_stop < res->afe.t_stop;
  double ts[5], tb;
  int ns;
  if (use_multi) {
    ns = res->switches;
    for (int k = 0; k < ns; ++k) ts[k] = res->t_switches[k];
    tb = res->t_brake;
  } else {
    ns = 1, ts[0] = res->afe.t_switch, tb = res->afe.t_cmd_d;
  }
  d->start_multi = use_multi;
  pneu_status st = pneu_sim_create(&c.sim, &c.q, err);
  if (st) return st;
  double z[NV], zn[NV], t_prev = NAN;
  int N = ns;
  map_bang(ts, ns, tb, z);
  for (;;) {
    c.N = N;
    set_bounds(&c, T1);
    const int before = d->cycles;
    if ((st = solve_level(&c, z, PNEU_OCP_MAXEVAL, err))) break;
    const int L = d->levels++;
    d->level_n[L] = N;
    d->level_t[L] = c.best_t;
    d->level_cycles[L] = d->cycles - before;
    if (!isfinite(c.best_t)) break;
    if (isfinite(t_prev) && fabs(t_prev - c.best_t) <= 1e-3) {
      d->converged = 1;
      break;
    }
    if (2 * N > PNEU_OCP_NMAX || d->levels == PNEU_OCP_LEVELS) break;
    t_prev = c.best_t;
    split(z, N, zn);
    N *= 2;
    memcpy(z, zn, (size_t)nvar(N) * sizeof *z);
  }
  if (st || !isfinite(c.best_t)) {
    pneu_sim_destroy(c.sim);
    if (!st) d->feasible = 0;
    return st;
  }
  d->feasible = 1;
  d->t = c.best_t;
  fill_direct(d, z, N);
  /* the second start at the same N: the answer moved (t0 2 ms earlier, every interval 10 %
   * longer, every rate ×0.8) */
  {
    double z2[NV];
    memcpy(z2, z, (size_t)nvar(N) * sizeof *z);
    z2[0] -= 0.002 / TAU;
    for (int k = 0; k < N; ++k) z2[1 + k] *= 1.1, z2[1 + N + k] *= 0.8;
    const int before = d->cycles;
    if ((st = solve_level(&c, z2, PNEU_OCP_MAXEVAL, err))) {
      pneu_sim_destroy(c.sim);
      return st;
    }
    d->t_second = c.best_t;
    d->second_cycles = d->cycles - before;
    if (isfinite(c.best_t) && c.best_t < d->t) { /* the better of the two is the answer */
      d->t_second = d->t;
      d->t = c.best_t;
      memcpy(z, z2, (size_t)nvar(N) * sizeof *z);
      fill_direct(d, z, N);
      d->second_better = 1;
    }
  }
  const int before = d->cycles;
  grad_check(&c, z, d);
  switching(&c, z, d);
  d->check_cycles = d->cycles - before;
  pneu_sim_destroy(c.sim);
  /* the cycle itself */
  pneu_optimal_cycle *cy = &res->direct_cycle;
  cy->params = res->afe.params;
  ocp_apply(z, N, &cy->params);
  return PNEU_OK;
}
