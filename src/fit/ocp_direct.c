/*
 * The time-optimal command of the full model by a direct method (issue 25 item 3; pneu_optimal
 * with method direct, include/pneudrive/fit.h; docs/optimal.md §3a).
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
 * located (pneu_ocp_cycle_run, src/solve/ocp_traj.c: pneu_sim_run's loop with the first rest
 * measured). The cost is not t_stop: t_stop jumps where the carriage, its speed falling to 0,
 * no longer sticks (the holding margin m = F_static + F_brake - |F| at the first rest crosses
 * 0: it slides back and rests again ~3 ms later; the three-switch command of docs/optimal.md §3
 * lies on that jump). The NLP is smooth where SLSQP works: minimise t_rest, the first rest
 * (= t_stop wherever the carriage sticks there), subject to |x_rest - X| <= 0.9·ΔL and
 * m >= M_MIN (1 N, beyond the solver's noise); the best point kept is positioned (within ±ΔL
 * over the dwell, valves final) with every constraint met within CTOL. Gradients by forward
 * differences (steps 1e-4 s in the times, 1e-2 in the rates, taken inwards at a bound); their
 * accuracy is checked at the solution against central differences (grad_fd, grad_cd) and
 * against the costate's (grad_adj).
 *
 * Refinement: N = 2 starts from the best multi-switch command found (or the one-switch AFE),
 * mapped on the grid (the mean rate over each interval); each level doubles N by splitting every
 * interval in two (the same command), until the time changes by at most 1 ms between levels or
 * N reaches PNEU_OCP_NMAX. The last level is solved again from a second start (the answer
 * moved); the two times are reported.
 *
 * The switching function at the solution from the costate (src/solve/ocp_adjoint.c: λ
 * integrated backwards along the stored trajectory with the jump conditions of its switches):
 * σ = ∂H/∂s = r·λ_u of L = t_rest + μ·(x_rest - X) - μ_m·m, the multipliers from the costate's
 * gradients (∇L = 0 on the variables inside their bounds); its sign where the spool moves is
 * checked against the rate there (s = -sign σ minimises H).
 */
#include <math.h>
#include <string.h>

#include <nlopt.h>

#include "solve/ocp_adjoint.h"
#include "fit/ocp_direct.h"
#include "solve/ocp_traj.h"

enum { NV = 2 * PNEU_OCP_NMAX + 1, NC = 3 /* the band's two sides, the holding margin */ };

static const double TAU = 0.01;     /* [s] scale of the time variables */
static const double D_TIME = 0.01;  /* forward-difference step of a time variable (×TAU) */
static const double D_RATE = 0.01;  /* ... of a rate */
static const double F_SCALE = 10.0; /* [N] scale of the holding margin's constraint */
static const double CTOL = 1e-3;   /* the constraints' tolerance (scaled: 0.45 µm of the band, 10 mN
                                       of the margin), SLSQP's and the best point's */
static const double M_MIN = 1.0;    /* [N] the holding margin asked at the first rest: a reserve
                                       beyond the solver's noise (~0.01 N), so that the answer
                                       sticks in every run of it, not only in the search's */

typedef struct ocp_ctx {
  pneu_sim *sim;
  pneu_params q;
  int N;
  double X, band, dl, t_pen;
  int *cycles;
  double lo[NV], hi[NV];
  /* the last evaluation (value and, if have_grad, the forward-difference gradients) */
  double zc[NV];
  int have, have_grad;
  double f, c[NC], gf[NV], gc[NC][NV];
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

/* One run at z: the cost t (the first rest, or the brake's engagement if later), the error
 * e = x - X and the holding margin m there, the cycle time and the held error (the worst over
 * the dwell, NaN without the valves final); 0 if it fails or never rests braked (the caller
 * penalises). */
typedef struct ocp_point {
  double t, e, m, t_stop, held;
} ocp_point;

static int ocp_run(ocp_ctx *c, const double *z, ocp_point *pt) {
  pneu_error err;
  ocp_cycle r;
  ocp_apply(z, c->N, &c->q);
  ++*c->cycles;
  if (pneu_ocp_cycle_run(c->sim, &c->q, NULL, &r, &err)) return 0;
  pt->t = fmax(r.t_rest, r.t_engaged);
  pt->e = r.x_rest - c->X;
  pt->m = r.margin;
  pt->t_stop = r.t_stop;
  pt->held = r.valves_final ? r.error_held : NAN;
  return r.rested && r.stopped && isfinite(pt->t) && isfinite(pt->e) && isfinite(pt->m);
}

static void ocp_values(const ocp_ctx *c, int ok, const ocp_point *pt, double *f, double *cv) {
  const double t = pt->t, e = pt->e, m = pt->m;
  if (!ok) {
    *f = c->t_pen / TAU;
    cv[0] = cv[1] = cv[2] = 1.0;
    return;
  }
  *f = t / TAU;
  cv[0] = (e - c->band) / c->band;
  cv[1] = (-c->band - e) / c->band;
  cv[2] = (M_MIN - m) / F_SCALE;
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
    ocp_point pt;
    const int ok = ocp_run(c, z, &pt);
    ocp_values(c, ok, &pt, &c->f, c->c);
    /* the best positioned point: the constraints met, within ±ΔL over the dwell */
    if (ok && c->c[0] <= CTOL && c->c[1] <= CTOL && c->c[2] <= CTOL && fabs(pt.held) <= c->dl &&
        pt.t_stop < c->best_t) {
      c->best_t = pt.t_stop;
      memcpy(c->best_z, z, bytes);
    }
  }
  if (!grad) return;
  double zp[NV];
  memcpy(zp, z, bytes);
  for (int j = 0; j < n; ++j) {
    const double d = fd_step(c, z, j);
    zp[j] = z[j] + d;
    ocp_point pt;
    double f, cv[NC];
    const int ok = ocp_run(c, zp, &pt);
    ocp_values(c, ok, &pt, &f, cv);
    zp[j] = z[j];
    c->gf[j] = (f - c->f) / d;
    for (int i = 0; i < NC; ++i) c->gc[i][j] = (cv[i] - c->c[i]) / d;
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
static double ocp_hold(unsigned n, const double *z, double *grad, void *ud) {
  return ocp_con(ud, 2, n, z, grad);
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
      nlopt_add_inequality_constraint(nl, ocp_hi, c, CTOL) < 0 ||
      nlopt_add_inequality_constraint(nl, ocp_lo, c, CTOL) < 0 ||
      nlopt_add_inequality_constraint(nl, ocp_hold, c, CTOL) < 0 ||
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

/* Forward and central differences of the cost (the first rest) at z (the test of the
 * gradients' accuracy): the forward ones as the search takes them, the central ones with the
 * same step on both sides (a variable at a bound: about the point half a step inside, both
 * sides within the bounds); and the central differences of the holding margin. */
static void grad_check(ocp_ctx *c, const double *z, pneu_optimal_direct *d) {
  const int n = nvar(c->N);
  double zp[NV];
  ocp_point p0, pf, pp, pm;
  d->grad_n = 0;
  d->grad_err = NAN;
  if (!ocp_run(c, z, &p0)) return;
  memcpy(zp, z, (size_t)n * sizeof *z);
  double num = 0.0, den = 0.0;
  for (int j = 0; j < n; ++j) {
    const double s = fd_step(c, z, j), h = fabs(s), unit = is_time(c->N, j) ? TAU : 1.0;
    double a = z[j] - h, b = z[j] + h;
    if (a < c->lo[j]) a = z[j], b = z[j] + h;
    if (b > c->hi[j]) a = z[j] - h, b = z[j];
    zp[j] = z[j] + s;
    int ok = ocp_run(c, zp, &pf);
    zp[j] = b;
    ok = ocp_run(c, zp, &pp) && ok;
    zp[j] = a;
    ok = ocp_run(c, zp, &pm) && ok;
    zp[j] = z[j];
    if (!ok) return;
    d->grad_fd[j] = (pf.t - p0.t) / (s * unit);
    d->grad_cd[j] = (pp.t - pm.t) / ((b - a) * unit);
    d->grad_cd_margin[j] = (pp.m - pm.m) / ((b - a) * unit);
    num += (d->grad_fd[j] - d->grad_cd[j]) * (d->grad_fd[j] - d->grad_cd[j]);
    den += d->grad_cd[j] * d->grad_cd[j];
  }
  d->grad_n = n;
  d->grad_err = den > 0 ? sqrt(num / den) : NAN;
}

/* Relative 2-norm |a - b| / |b| over n entries. */
static double rel_err(const double *a, const double *b, int n) {
  double num = 0.0, den = 0.0;
  for (int j = 0; j < n; ++j) num += (a[j] - b[j]) * (a[j] - b[j]), den += b[j] * b[j];
  return den > 0 ? sqrt(num / den) : NAN;
}

/* The costate at the solution (src/solve/ocp_adjoint.c): the gradients of the cost and of the
 * holding margin from it against the central differences of grad_check; the multipliers of
 * the active constraints (∇t + μ·∇x - μ_m·∇m = 0 on the variables inside their bounds, least
 * squares); the switching function σ = ∂H/∂s of L at PNEU_OCP_SIGMA of the samples from 2 ms
 * before t0 to the rest, and its sign where the spool moves. */
static void switching(ocp_ctx *c, const double *z, pneu_optimal_direct *d) {
  const int N = c->N, nz = nvar(N);
  ocp_apply(z, N, &c->q);
  ocp_traj tr = {.dt = PNEU_OCP_DT_COSTATE};
  ocp_costate cs = {0};
  ocp_cycle r;
  pneu_error err;
  d->sigma_n = 0;
  d->adj_err = d->adj_err_margin = d->margin = NAN;
  ++*c->cycles;
  if (pneu_ocp_cycle_run(c->sim, &c->q, &tr, &r, &err) || !r.rested ||
      pneu_ocp_costate_solve(c->sim, &tr, &cs, &err)) {
    pneu_ocp_traj_free(&tr);
    return;
  }
  d->margin = r.margin;
  double g[OCP_NF * NV];
  pneu_ocp_costate_gradient(c->sim, &tr, &cs, &c->q, N, TAU, g);
  for (int j = 0; j < nz; ++j) {
    const double unit = is_time(N, j) ? TAU : 1.0;
    d->grad_adj[j] = g[OCP_F_TIME * nz + j] / unit;
    d->grad_adj_margin[j] = g[OCP_F_MARGIN * nz + j] / unit;
  }
  if (d->grad_n == nz) {
    d->adj_err = rel_err(d->grad_adj, d->grad_cd, nz);
    d->adj_err_margin = rel_err(d->grad_adj_margin, d->grad_cd_margin, nz);
  }
  /* the multipliers, on the variables strictly inside their bounds */
  const double e = r.x_rest - c->X;
  const int band_on = fabs(fabs(e) - c->band) <= 0.02 * c->band, hold_on = r.margin <= M_MIN + 1.0;
  double A[2][2] = {{0}}, b[2] = {0};
  const double *gt = g + OCP_F_TIME * nz, *gx = g + OCP_F_POS * nz, *gm = g + OCP_F_MARGIN * nz;
  for (int j = 0; j < nz; ++j) {
    if (z[j] <= c->lo[j] + 1e-6 || z[j] >= c->hi[j] - 1e-6) continue;
    const double col[2] = {band_on ? gx[j] : 0.0, hold_on ? -gm[j] : 0.0};
    for (int p = 0; p < 2; ++p) {
      b[p] -= col[p] * gt[j];
      for (int q = 0; q < 2; ++q) A[p][q] += col[p] * col[q];
    }
  }
  for (int p = 0; p < 2; ++p)
    if (A[p][p] == 0.0) A[p][p] = 1.0; /* an inactive (or unseen) constraint: μ = 0 */
  const double det = A[0][0] * A[1][1] - A[0][1] * A[1][0];
  d->mu = det != 0 ? (b[0] * A[1][1] - b[1] * A[0][1]) / det : 0.0;
  d->mu_margin = det != 0 ? (A[0][0] * b[1] - A[1][0] * b[0]) / det : 0.0;
  const double w[OCP_NF] = {1.0, d->mu, -d->mu_margin};
  /* σ from 2 ms before t0 to the rest */
  const double t0 = z[0] * TAU - 0.002;
  int k0 = 0;
  while (k0 + 1 < tr.ns && tr.t[k0] < t0) ++k0;
  const int span = tr.ns - k0;
  double smax = 0.0;
  for (int i = 0; i < PNEU_OCP_SIGMA && span > 0; ++i) {
    const int k = k0 + (int)((double)i * (span - 1) / (PNEU_OCP_SIGMA - 1) + 0.5);
    int free_;
    const double s = pneu_ocp_sigma(c->sim, &tr, &cs, w, k, &free_);
    const pneu_modes *m = &tr.m[tr.seg[k]];
    d->sigma_t[d->sigma_n] = tr.t[k];
    d->sigma[d->sigma_n] = s;
    d->sigma_rate[d->sigma_n] = free_ ? m->prop.dir * m->prop.speed : 0.0;
    ++d->sigma_n;
    if (free_) smax = fmax(smax, fabs(s));
  }
  d->sigma_eps = tr.dt;
  d->sigma_agree = d->sigma_violate = 0;
  for (int i = 0; i < d->sigma_n; ++i) {
    const double sr = d->sigma_rate[i] * d->sigma[i];
    if (d->sigma_rate[i] == 0.0 || fabs(d->sigma[i]) <= 0.05 * smax) continue;
    if (sr < 0) ++d->sigma_agree;
    else ++d->sigma_violate;
  }
  pneu_ocp_costate_free(&cs);
  pneu_ocp_traj_free(&tr);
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
  ocp_ctx c = {.X = X, .band = 0.9 * dl, .dl = dl, .cycles = &d->cycles};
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
