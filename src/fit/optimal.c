/*
 * The time-optimal command AFE of Fig. 1 beside the tuned trapezoid ABCDE (issue 12). See
 * include/pneudrive/fit.h, pneu_optimal, and docs/optimal.md.
 *
 * Both searches rest on one fact: the rest position x_stop grows with the point of the last
 * command (AFE's switch F; the trapezoid's brake point D), and so does the time at rest, so the
 * shortest cycle within the band |x_stop - X| <= ΔL rests at its near edge. Each solves
 * x_stop = X - 0.9·ΔL (a margin of a tenth of the band keeps the result inside it) for that
 * point by the Illinois variant of regula falsi (rest_at_aim), every evaluation a full nonlinear
 * run. AFE: F on [x_init + 1e-3·L, X]. ABCDE: D on [X - 30 mm, X + 2 mm] for each slow-down
 * point B; a later B keeps full speed longer, so the cycle T(B) of that D usually falls as B
 * nears the target: B is tried at its upper bound X - 31 mm and one step inside it, and only if
 * the step inside is faster, or no D rests within the band with B at the bound, is T(B)
 * minimised over B's whole range by golden section (T(B) taken as unimodal, an infeasible B as
 * worse than any feasible one).
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <nlopt.h>

#include "fit/ocp_direct.h"
#include "pneudrive/fit.h"

pneu_optimal_options pneu_optimal_default_options(void) {
  return (pneu_optimal_options){
      .target = NAN, .accuracy = 5e-4, .switches = 1, .tune_abcde = 1, .pmp = 1};
}

typedef struct cycle_run {
  int ok, stopped, reached; /* reached: the varied command happened */
  double x_stop, t_stop, v_max, t_switch, t_cmd_d;
  double error_held; /* pneu_result_held_error: the worst x - X over the dwell, NaN if the
                      * valves were not final at the stop */
} cycle_run;

/* The search of one switch point: *field (inside *q) is varied; t_cmd[cmd] is its command. */
typedef struct rest_search {
  pneu_sim *sim;
  pneu_params *q;
  double *field;
  int cmd;
  double aim, tol; /* x_stop aimed at, and how close is close enough */
  int *evals;
  const double *delta; /* the trapezoid: x_close = x_brake + *delta follows D (else NULL) */
} rest_search;

static cycle_run run_at(const rest_search *rs, double x) {
  cycle_run r = {0};
  pneu_error e;
  pneu_result res;
  if (rs->delta) rs->q->control.x_close = fmin(rs->q->cylinder.stroke, x + *rs->delta);
  *rs->field = x;
  ++*rs->evals;
  if (pneu_sim_set_params(rs->sim, rs->q, &e) || pneu_sim_run(rs->sim, NULL, &res, &e)) return r;
  r.ok = 1;
  r.stopped = res.stopped;
  r.reached = !isnan(res.t_cmd[rs->cmd]);
  r.x_stop = res.x_stop;
  r.error_held = pneu_result_held_error(&res);
  r.t_stop = res.t_stop;
  r.v_max = res.v_max;
  r.t_switch = res.t_cmd[1];
  r.t_cmd_d = res.t_cmd[3];
  return r;
}

/* A run that fails or never rests has overshot (e.g. through the high end stop): beyond the
 * aim, with no value (NaN). */
static int overshot(const cycle_run *r) { return !r->ok || !r->stopped; }
static int stalled(const cycle_run *r) { return r->ok && !r->stopped && !r->reached; }

/*
 * Solve x_stop(x) = aim on [lo, hi] (x_stop(lo) <= aim, run rl; x_stop(hi) >= aim or an
 * overshoot, run rh) by Illinois regula falsi, bisecting while the upper end has no value.
 * *best, *xbest: the run nearest the aim. Returns 0, or 1 if a run stalled before its command
 * (at *xbest): a drive too weak for the target.
 */
static int rest_at_aim(const rest_search *rs, double lo, double hi, cycle_run rl, cycle_run rh,
                       cycle_run *best, double *xbest) {
  double fl = rl.x_stop - rs->aim, fh = overshot(&rh) ? NAN : rh.x_stop - rs->aim;
  *best = rl, *xbest = lo;
  if (!isnan(fh) && fabs(fh) < fabs(fl)) *best = rh, *xbest = hi;
  int side = 0;
  for (int it = 0; it < 100 && hi - lo > 1e-7 && fabs(best->x_stop - rs->aim) > rs->tol; ++it) {
    const double x = isnan(fh) ? 0.5 * (lo + hi) : (lo * fh - hi * fl) / (fh - fl);
    const cycle_run r = run_at(rs, x);
    if (stalled(&r)) {
      *xbest = x;
      return 1;
    }
    const int over = overshot(&r);
    const double f = over ? NAN : r.x_stop - rs->aim;
    if (!over && fabs(f) < fabs(best->x_stop - rs->aim)) *best = r, *xbest = x;
    if (over || f > 0) {
      hi = x, fh = f;
      if (side == 1 && !isnan(fh)) fl *= 0.5; /* Illinois: halve the stale end */
      side = 1;
    } else {
      lo = x, fl = f;
      if (side == -1 && !isnan(fh)) fh *= 0.5;
      side = -1;
    }
  }
  return 0;
}

/* The field of the drive's body's parameter KEY, carriage.KEY: the instance's own where it
 * carries them (carriage.* is the old name of the article's body, pneu_param_lookup), else the
 * group's; NULL if no one body is the drive's. */
static double *body_field(pneu_params *q, const char *key) {
  pneu_param_info in;
  return pneu_param_lookup(q, key, &in) ? (double *)pneu_param_ptr(q, &in) : NULL;
}

/* carriage.x_init of p, where the engine reads it (body_field). */
static double body_x_init(const pneu_params *p) {
  pneu_param_info in;
  return pneu_param_lookup(p, "carriage.x_init", &in)
             ? *(const double *)(const void *)((const char *)p + in.offset)
             : p->carriage.x_init;
}

static void fill(pneu_optimal_cycle *c, const cycle_run *r, double target, double dl) {
  c->t_stop = r->t_stop;
  c->error = r->x_stop - target;
  c->v_max = r->v_max;
  c->t_switch = r->t_switch;
  c->t_cmd_d = r->t_cmd_d;
  c->error_held = r->error_held;
  c->feasible = fabs(r->error_held) <= dl; /* held over the dwell, valves final */
}

static pneu_status search_afe(const pneu_params *p, double X, double dl, pneu_optimal_result *res,
                              pneu_error *err) {
  pneu_params *q = &res->afe.params;
  *q = *p;
  q->control.strategy = PNEU_STRATEGY_AFE;
  q->control.switch_kind = PNEU_SWITCH_POSITION;
  q->control.x_target = X;
  const double L = q->cylinder.stroke;
  double lo = body_x_init(q) + 1e-3 * L, hi = X;
  if (hi >= L) hi = L - 1e-6;
  q->control.x_switch = lo;
  rest_search rs = {.q = q, .field = &q->control.x_switch, .cmd = 1, .aim = X - 0.9 * dl,
                    .tol = 0.02 * dl, .evals = &res->evals};
  pneu_status st = pneu_sim_create(&rs.sim, q, err);
  if (st) return st;
  res->aim = rs.aim;
  const cycle_run rl = run_at(&rs, lo), rh = run_at(&rs, hi);
  cycle_run best;
  double xbest;
  /* a run that never reaches F is a drive too weak for the target */
  if (stalled(&rh)) {
    pneu_sim_destroy(rs.sim);
    return pneu_error_set(err, PNEU_ECONSIST,
                          "optimal: the drive cannot reach the target %g m: under full "
                          "acceleration it stalls before %g m (supply too weak against the "
                          "external force or the friction?)",
                          X, hi);
  }
  if (!overshot(&rh) && rh.x_stop < rs.aim) {
    pneu_sim_destroy(rs.sim);
    return pneu_error_set(err, PNEU_ECONSIST,
                          "optimal: the drive cannot reach the target %g m: with full "
                          "acceleration up to it it rests at %g m",
                          X, rh.x_stop);
  }
  if (overshot(&rl) || rl.x_stop > rs.aim) {
    pneu_sim_destroy(rs.sim);
    return pneu_error_set(err, PNEU_ERANGE,
                          "optimal: target %g m is too close to the start %g m: a switch at once "
                          "already carries the carriage beyond it",
                          X, body_x_init(p));
  }
  const int weak = rest_at_aim(&rs, lo, hi, rl, rh, &best, &xbest);
  pneu_sim_destroy(rs.sim);
  if (weak)
    return pneu_error_set(err, PNEU_ECONSIST,
                          "optimal: the drive cannot reach the target %g m: it stalls "
                          "before %g m", X, xbest);
  q->control.x_switch = xbest;
  res->x_switch = xbest;
  fill(&res->afe, &best, X, dl);
  return PNEU_OK;
}

/* ---- the trapezoid ABCDE at the same accuracy ----------------------------------------------- */

/*
 * The trapezoid's points over their whole admissible box x_init < B < D <= C <= L: the slow-down
 * B, the brake D and the close point C = D + δ (supply and drain shut). A trapezoid at rest
 * before its close point keeps the supply open and is not positioned (pneu_plc_final), so
 * δ <= x_stop - D; within that, for each (B, δ) the brake point D that rests at the aim is the
 * root of x_stop(D) = aim on [B + 0.1 mm, X + 2 mm]. T(B) at δ = 0 (C with D) is scanned at
 * ABCDE_SCAN points over B's range [max(0.2 X, x_init + 10 mm), X - 1 mm] and refined by golden
 * section between the best scanned point's neighbours (T(B) taken as unimodal there, an
 * infeasible B as worse); then, at that B, δ by golden section on [0, δ_max] (δ_max the stopping
 * distance from D at δ = 0): a coordinate search, checked against the general tuner over the
 * same box (tests/test_optimal.c).
 */
enum { ABCDE_SCAN = 12 };

typedef struct abcde_ctx {
  rest_search rs;
  double X, dl, L;
  double delta; /* C - D */
  double best_T, best_b, best_d, best_delta;
  cycle_run best;
  int have;
} abcde_ctx;

/* T(B) at c->delta: the cycle with the slow-down at b and the brake point D that rests at the
 * aim (INFINITY if none rests, positioned within the band, in D's range). */
static double abcde_T(abcde_ctx *c, double b) {
  pneu_params *q = c->rs.q;
  q->control.x_slow = b;
  const double d_lo = b + 1e-4, d_hi = fmin(c->X + 0.002, c->L - c->delta);
  if (!(d_lo < d_hi)) return INFINITY;
  /* C follows D: the search varies x_brake, run_at moves the close point with it */
  const cycle_run rl = run_at(&c->rs, d_lo), rh = run_at(&c->rs, d_hi);
  cycle_run r = rl;
  double d = d_lo;
  const int bracket = !overshot(&rl) && rl.x_stop <= c->rs.aim &&
                      (overshot(&rh) || rh.x_stop >= c->rs.aim);
  if (bracket && rest_at_aim(&c->rs, d_lo, d_hi, rl, rh, &r, &d)) r.ok = 0;
  const int feasible = bracket && r.ok && fabs(r.error_held) <= c->dl;
  const double T = feasible ? r.t_stop : INFINITY;
  if (!c->have || T < c->best_T) { /* the first, else the fastest feasible */
    c->best_T = T, c->best = r, c->best_b = b, c->best_d = d, c->best_delta = c->delta;
    c->have = 1;
  }
  return T;
}

/* The minimum of f on [lo, hi] by golden section to tol (f unimodal there; INFINITY is worse
 * than any finite value; both infinite: towards lo, where the band is reached). */
static double abcde_golden(abcde_ctx *c, double (*f)(abcde_ctx *, double), double lo, double hi,
                           double tol) {
  const double g = 0.5 * (sqrt(5.0) - 1.0);
  double a = hi - g * (hi - lo), b = lo + g * (hi - lo);
  double Ta = f(c, a), Tb = f(c, b);
  while (hi - lo > tol) {
    if (Ta <= Tb) {
      hi = b, b = a, Tb = Ta;
      a = hi - g * (hi - lo);
      Ta = f(c, a);
    } else {
      lo = a, a = b, Ta = Tb;
      b = lo + g * (hi - lo);
      Tb = f(c, b);
    }
  }
  return Ta <= Tb ? a : b;
}

/* T(δ) at the best B so far. */
static double abcde_T_delta(abcde_ctx *c, double delta) {
  c->delta = delta;
  return abcde_T(c, c->best_b);
}

static pneu_status tune_abcde(const pneu_params *p, double X, double dl, pneu_optimal_result *res,
                              pneu_error *err) {
  pneu_params *q = &res->abcde.params;
  *q = *p;
  q->control.strategy = PNEU_STRATEGY_ABCDE;
  q->netlist.n = 0; /* the on/off Р2 of the reference netlist */
  q->control.x_target = X;
  const double L = q->cylinder.stroke;
  const double b_lo = fmax(0.2 * X, body_x_init(q) + 0.01), b_hi = X - 0.001;
  if (!(b_lo < b_hi))
    return pneu_error_set(err, PNEU_ERANGE, "optimal: target %g m too close to the start for "
                          "the trapezoid's slow-down", X);
  abcde_ctx c = {.rs = {.q = q, .field = &q->control.x_brake, .cmd = 3, .aim = X - 0.9 * dl,
                        .tol = 0.02 * dl, .evals = &res->abcde_evals},
                 .X = X, .dl = dl, .L = L};
  c.rs.delta = &c.delta;
  q->control.x_slow = b_lo;
  q->control.x_brake = q->control.x_close = b_lo + 1e-4;
  pneu_status st = pneu_sim_create(&c.rs.sim, q, err);
  if (st) return st;
  /* B: a scan, then golden section between the best point's neighbours */
  double Ts[ABCDE_SCAN], bs[ABCDE_SCAN];
  int k = 0;
  for (int i = 0; i < ABCDE_SCAN; ++i) {
    bs[i] = b_lo + (b_hi - b_lo) * i / (ABCDE_SCAN - 1);
    Ts[i] = abcde_T(&c, bs[i]);
    if (Ts[i] < Ts[k]) k = i;
  }
  if (isfinite(Ts[k]))
    (void)abcde_golden(&c, abcde_T, bs[k > 0 ? k - 1 : 0], bs[k < ABCDE_SCAN - 1 ? k + 1 : k],
                       2e-4);
  /* δ at the best B: up to the stopping distance from D */
  if (isfinite(c.best_T)) {
    const double dmax = c.best.x_stop - c.best_d;
    if (dmax > 2e-4) (void)abcde_golden(&c, abcde_T_delta, 0.0, dmax, 2e-4);
  }
  pneu_sim_destroy(c.rs.sim);
  q->control.x_slow = c.best_b;
  q->control.x_brake = c.best_d;
  q->control.x_close = fmin(L, c.best_d + c.best_delta);
  fill(&res->abcde, &c.best, X, dl);
  return PNEU_OK;
}

/* The cycle of cy->params once more: its time, errors and feasibility. */
static pneu_status cycle_of(pneu_optimal_cycle *cy, double X, double dl, int *runs,
                            pneu_error *err) {
  pneu_sim *sim = NULL;
  pneu_result r;
  pneu_status st = pneu_sim_create(&sim, &cy->params, err);
  ++*runs;
  if (!st) st = pneu_sim_run(sim, NULL, &r, err);
  pneu_sim_destroy(sim);
  if (st) return st;
  cy->t_stop = r.t_stop;
  cy->error = r.x_stop - X;
  cy->v_max = r.v_max;
  cy->t_switch = r.t_cmd[1];
  cy->t_cmd_d = r.t_cmd[3];
  cy->error_held = pneu_result_held_error(&r);
  cy->feasible = pneu_result_within(&r, dl);
  return PNEU_OK;
}

/* ---- more switches: NLopt COBYLA over the switch times and the brake time ----------------- */

/* Variables z: z[0] = t_1, z[k] = t_(k+1) - t_k (k < N), z[N] = t_brake - t_N: all durations,
 * so the switch times stay in order under any step of the optimiser. */
typedef struct multi_ctx {
  pneu_sim *sim;
  pneu_params q;
  int N;
  double X, band, t_pen;
  double last[5];
  int have;
  double t, hi, lo; /* last evaluation: t_stop, the constraints (x - X - band), (X - band - x) */
  int evals;
  double best_t, best_z[5];
} multi_ctx;

static void multi_apply(const double *z, int N, pneu_params *q) {
  pneu_table *pr = &q->control.profile;
  double t = 0.0;
  pr->n = N + 1;
  pr->x[0] = 0.0;
  pr->y[0] = 1.0;
  for (int k = 0; k < N; ++k) {
    t += z[k];
    pr->x[k + 1] = t;
    pr->y[k + 1] = k % 2 ? 1.0 : -1.0;
  }
  q->control.t_brake = t + z[N];
}

static void multi_eval(multi_ctx *c, const double *z) {
  const unsigned n = (unsigned)c->N + 1;
  if (c->have && memcmp(z, c->last, n * sizeof *z) == 0) return;
  memcpy(c->last, z, n * sizeof *z);
  c->have = 1;
  ++c->evals;
  multi_apply(z, c->N, &c->q);
  pneu_error e;
  pneu_result r;
  c->t = c->t_pen;
  c->hi = c->lo = 1.0;
  if (pneu_sim_set_params(c->sim, &c->q, &e) || pneu_sim_run(c->sim, NULL, &r, &e) ||
      isnan(pneu_result_held_error(&r)))
    return;
  c->t = r.t_stop;
  const double eh = pneu_result_held_error(&r); /* the worst over the dwell */
  c->hi = (eh - c->band) / c->band;
  c->lo = (-c->band - eh) / c->band;
  if (c->hi <= 0 && c->lo <= 0 && c->t < c->best_t) {
    c->best_t = c->t;
    memcpy(c->best_z, z, n * sizeof *z);
  }
}

static double multi_obj(unsigned n, const double *z, double *grad, void *ud) {
  (void)n;
  (void)grad;
  multi_eval(ud, z);
  return ((multi_ctx *)ud)->t;
}
static double multi_hi(unsigned n, const double *z, double *grad, void *ud) {
  (void)n;
  (void)grad;
  multi_eval(ud, z);
  return ((multi_ctx *)ud)->hi;
}
static double multi_lo(unsigned n, const double *z, double *grad, void *ud) {
  (void)n;
  (void)grad;
  multi_eval(ud, z);
  return ((multi_ctx *)ud)->lo;
}

static pneu_status search_multi(pneu_optimal_result *res, double X, double dl, int N,
                                int *runs, pneu_error *err) {
  multi_ctx c = {.N = N, .X = X, .band = 0.9 * dl, .best_t = INFINITY};
  c.q = res->afe.params;
  c.q.control.strategy = PNEU_STRATEGY_PROFILE;
  const double tF = res->afe.t_switch, tD = res->afe.t_cmd_d, T1 = res->afe.t_stop;
  c.t_pen = c.q.sim.t_end + 1.0;
  const unsigned n = (unsigned)N + 1;
  double lo[5], hi[5], step[5], z[5], f;
  for (unsigned j = 0; j < n; ++j) lo[j] = 1e-4, hi[j] = T1, step[j] = 0.01;
  nlopt_opt nl = nlopt_create(NLOPT_LN_COBYLA, n);
  pneu_status st = pneu_sim_create(&c.sim, &c.q, err);
  if (st) {
    if (nl) nlopt_destroy(nl);
    return st;
  }
  if (!nl || nlopt_set_lower_bounds(nl, lo) < 0 || nlopt_set_upper_bounds(nl, hi) < 0 ||
      nlopt_set_min_objective(nl, multi_obj, &c) < 0 ||
      nlopt_add_inequality_constraint(nl, multi_hi, &c, 1e-3) < 0 ||
      nlopt_add_inequality_constraint(nl, multi_lo, &c, 1e-3) < 0 ||
      nlopt_set_maxeval(nl, 150) < 0 || nlopt_set_xtol_abs1(nl, 1e-5) < 0 ||
      nlopt_set_initial_step(nl, step) < 0) {
    if (nl) nlopt_destroy(nl);
    pneu_sim_destroy(c.sim);
    return pneu_error_set(err, PNEU_EINVAL, "optimal: NLopt setup failed");
  }
  /* starts: the one-switch optimum with the extra arcs 3 ms long and the brake at its v = 0;
   * the same braked halfway through the last arc; switches spread evenly over [0, t_D] */
  for (int s = 0; s < 3; ++s) {
    if (s < 2) {
      z[0] = tF;
      double t = tF;
      for (int k = 1; k < N; ++k) z[k] = 0.003, t += 0.003;
      z[N] = fmax(2e-4, (s ? 0.5 : 1.0) * (tD - t));
    } else {
      for (int k = 0; k < N; ++k) z[k] = (k ? 0.5 : 1.0) * tD / N;
      z[N] = 0.5 * tD / N;
    }
    for (unsigned j = 0; j < n; ++j) z[j] = fmin(fmax(z[j], lo[j]), hi[j]);
    (void)nlopt_optimize(nl, z, &f); /* maxeval or a tolerance: both leave the best seen */
  }
  nlopt_destroy(nl);
  pneu_sim_destroy(c.sim);
  res->multi_evals = c.evals;
  pneu_optimal_cycle *m = &res->multi;
  m->params = c.q;
  if (!isfinite(c.best_t)) { /* nothing feasible found: report the one-switch command */
    m->feasible = 0;
    res->one_switch_optimal = 1;
    for (unsigned j = 0; j < n; ++j) c.best_z[j] = c.last[j];
  }
  multi_apply(c.best_z, N, &m->params);
  double t = 0.0;
  for (int k = 0; k < N; ++k) res->t_switches[k] = (t += c.best_z[k]);
  res->t_brake = m->params.control.t_brake;
  /* the chosen command once more, for its cycle */
  st = cycle_of(m, X, dl, runs, err);
  if (st) return st;
  m->t_switch = res->t_switches[0];
  res->one_switch_optimal = !(m->feasible && m->t_stop < res->afe.t_stop - 1e-3);
  return PNEU_OK;
}

/* The multi-switch searches of N = 2, 3 and 4 switches, the fastest positioned one kept in
 * res (its command, switches and cycle); res->multi_evals counts the runs of all three. None
 * positioned: the two-switch search's result, as a search of 2 alone gives. */
static pneu_status search_multi_best(pneu_optimal_result *res, double X, double dl, int *runs,
                                     pneu_error *err) {
  pneu_optimal_cycle best = {0};
  double best_ts[4] = {0}, best_tb = 0.0, best_t = INFINITY;
  int best_n = 0, best_one = 1, evals = 0;
  for (int n = 2; n <= 4; ++n) {
    pneu_status st = search_multi(res, X, dl, n, runs, err);
    if (st) return st;
    evals += res->multi_evals;
    const pneu_optimal_cycle *m = &res->multi;
    if (m->feasible) res->t_multi_tried[n - 1] = m->t_stop;
    if (n == 2 || (m->feasible && m->t_stop < best_t)) {
      best = *m;
      memcpy(best_ts, res->t_switches, sizeof best_ts);
      best_tb = res->t_brake;
      best_one = res->one_switch_optimal;
      best_n = n;
      best_t = m->feasible ? m->t_stop : INFINITY;
    }
  }
  res->multi = best;
  memcpy(res->t_switches, best_ts, sizeof best_ts);
  res->t_brake = best_tb;
  res->one_switch_optimal = best_one;
  res->switches = best_n;
  res->multi_evals = evals;
  return PNEU_OK;
}

/* ---- the maximum principle, numerically ---------------------------------------------------- */

/*
 * The one-switch solution u*(t) = +1 before F, -1 after, minimises J = t_stop + μ·(x_stop - X)
 * (the time, with the accuracy constraint x_stop = X adjoined; μ from the switch itself, where
 * dJ/dt_F = 0: μ = -(dt_stop/dt_F)/(dx_stop/dt_F)). Pontryagin's principle says no needle
 * variation lowers J to first order: replacing u* by the other value on [s, s + ε] changes J by
 * δJ(s) ≈ [H(other) - H(u*)]·ε >= 0, with H = λ·f the Hamiltonian along the solution. So the
 * switching function σ(s) = H(+1) - H(-1) = -u*(s)·δJ(s)/ε is measured without a costate: one
 * run per needle (strategy profile; none within 2 eps of F, where σ passes through 0 and a
 * needle is a shift of F, second order). PMP holds if σ < 0 before F (u = +1 minimises H), σ > 0
 * after, i.e. σ changes sign once, at F. With the stepper's rate limit the spool follows a
 * needle of the command as a triangle (the variation is of the command, the plant's control
 * input; u itself is a state), which keeps δJ of one sign but O(ε²·r) in size.
 */
static int pmp_run(pneu_sim *sim, pneu_params *q, const double *tx, const double *uy, int n,
                   double *T, double *x, int *runs) {
  pneu_error e;
  ++*runs;
  pneu_result r;
  q->control.profile.n = n;
  for (int i = 0; i < n; ++i) q->control.profile.x[i] = tx[i], q->control.profile.y[i] = uy[i];
  if (pneu_sim_set_params(sim, q, &e) || pneu_sim_run(sim, NULL, &r, &e) || !r.stopped) return 0;
  *T = r.t_stop;
  *x = r.x_stop;
  return 1;
}

static void pmp_check(pneu_optimal_result *res, int *runs) {
  pneu_optimal_pmp *pm = &res->pmp;
  memset(pm, 0, sizeof *pm);
  pm->t_change = pm->mu = NAN;
  pneu_params q = res->afe.params;
  q.control.strategy = PNEU_STRATEGY_PROFILE;
  q.control.t_brake = 0.0;
  q.control.dwell = 0.0; /* J needs the stop only, which the dwell does not change (test_dwell) */
  const double tF = res->afe.t_switch, tD = res->afe.t_cmd_d;
  const double h = 1e-3, eps = pm->eps = 2e-3;
  pneu_sim *sim = NULL;
  pneu_error e;
  if (!(tF > 4 * eps) || !(tD > tF + 4 * eps) || pneu_sim_create(&sim, &q, &e)) return;
  double T0, x0, Tp, xp, Tm, xm;
  const double one[2] = {1, -1};
  double tx[4] = {0, tF};
  int ok = pmp_run(sim, &q, tx, one, 2, &T0, &x0, runs);
  tx[1] = tF + h;
  ok = ok && pmp_run(sim, &q, tx, one, 2, &Tp, &xp, runs);
  tx[1] = tF - h;
  ok = ok && pmp_run(sim, &q, tx, one, 2, &Tm, &xm, runs);
  if (!ok || !(fabs(xp - xm) > 0)) {
    pneu_sim_destroy(sim);
    return;
  }
  pm->mu = -((Tp - Tm) / (2 * h)) / ((xp - xm) / (2 * h));
  /* PNEU_PMP_BEFORE needles evenly up to 3 eps before F, PNEU_PMP_AFTER from 2 eps after F to
   * 1.5 eps before v = 0 (the braking arc is short and where the principle is in question) */
  const int n1 = PNEU_PMP_BEFORE, n2 = PNEU_PMP_AFTER;
  const double a2 = tF + 2 * eps, b2 = tD - 1.5 * eps;
  double last_s = NAN, last_sig = NAN;
  for (int j = 0; j < n1 + n2; ++j) {
    const double s = j < n1 ? (tF - 3 * eps) * (j + 1) / n1 : a2 + (b2 - a2) * (j - n1) / (n2 - 1);
    if (!(s > 0) || (j >= n1 && !(b2 > a2))) continue;
    const int before = s < tF;
    double ux[4], uy[4], T, x;
    ux[0] = 0, uy[0] = 1;
    if (before) {
      ux[1] = s, uy[1] = -1, ux[2] = s + eps, uy[2] = 1, ux[3] = tF, uy[3] = -1;
    } else {
      ux[1] = tF, uy[1] = -1, ux[2] = s, uy[2] = 1, ux[3] = s + eps, uy[3] = -1;
      if (s <= tF + 1e-9) continue;
    }
    if (!pmp_run(sim, &q, ux, uy, 4, &T, &x, runs)) continue;
    const double dJ = (T - T0) + pm->mu * (x - x0);
    const double sig = -(before ? 1.0 : -1.0) * dJ / eps;
    const int k = pm->n++;
    pm->s[k] = s;
    pm->sigma[k] = sig;
    /* below the solvers' noise (1e-7 s of J per needle) the sign is not counted */
    if (fabs(dJ) <= 1e-7) continue;
    if ((before && sig > 0) || (!before && sig < 0)) ++pm->violations;
    if (isfinite(last_sig) && (last_sig > 0) != (sig > 0)) {
      ++pm->sign_changes;
      if (isnan(pm->t_change))
        pm->t_change = last_s + (s - last_s) * last_sig / (last_sig - sig);
    }
    last_s = s;
    last_sig = sig;
  }
  pneu_sim_destroy(sim);
  pm->holds = pm->n > 0 && pm->violations == 0 && pm->sign_changes == 1;
}

const char *pneu_sens_name(int i) {
  static const char *n[PNEU_SENS_COUNT] = {"mass", "p_supply", "friction", "F_ext"};
  return i >= 0 && i < PNEU_SENS_COUNT ? n[i] : NULL;
}

/* The final error's change for +1 % of each unknown, the command kept: against the cycle's own
 * untraced rest position, target + cy->error (the searches ran it; a traced run rests ~1 µm
 * apart, the sensitivities' order of size for the mass). */
static void sensitivities(pneu_optimal_cycle *cy, double target, int *runs) {
  pneu_sim *sim = NULL;
  pneu_error e;
  for (int i = 0; i < PNEU_SENS_COUNT; ++i) cy->sens[i] = NAN;
  if (!(cy->t_stop > 0) || pneu_sim_create(&sim, &cy->params, &e)) return; /* not at rest */
  const double x0 = target + cy->error;
  for (int i = 0; i < PNEU_SENS_COUNT; ++i) {
    pneu_params q = cy->params;
    q.control.dwell = 0.0; /* the rest position only: the dwell does not change it */
    /* the body's own parameters where it carries them (body_field), not a group none reads */
    static const char *const keys[PNEU_SENS_COUNT][3] = {
        [PNEU_SENS_MASS] = {"carriage.mass"},
        [PNEU_SENS_FRICTION] = {"carriage.k_visc", "carriage.F_coulomb", "carriage.F_static"},
        [PNEU_SENS_F_EXT] = {"carriage.F_ext"}};
    int missing = 0;
    if (i == PNEU_SENS_P_SUPPLY) q.gas.p_supply *= 1.01;
    for (int k = 0; k < 3 && keys[i][k]; ++k) {
      double *f = body_field(&q, keys[i][k]);
      if (f) *f *= 1.01;
      missing |= !f;
    }
    if (missing) continue; /* no one body: its sensitivity stays NaN */
    pneu_result r;
    ++*runs;
    if (!pneu_sim_set_params(sim, &q, &e) && !pneu_sim_run(sim, NULL, &r, &e) && r.stopped)
      cy->sens[i] = r.x_stop - x0;
  }
  pneu_sim_destroy(sim);
}

/* Peak chamber pressures and speed of a cycle, from its trace. */
static pneu_status peaks(pneu_optimal_cycle *cy, int *runs, pneu_error *err) {
  pneu_trace tr;
  pneu_trace_init(&tr);
  pneu_sim *sim = NULL;
  pneu_result r;
  pneu_status st = pneu_sim_create(&sim, &cy->params, err);
  ++*runs;
  if (!st) st = pneu_sim_run(sim, &tr, &r, err);
  pneu_sim_destroy(sim);
  cy->p1_max = cy->p2_max = 0.0;
  if (!st) {
    cy->v_max = r.v_max; /* with a trace: at every output instant, not only events */
    cy->air_kg = r.air_kg;
    cy->air_nl = 1e3 * r.air_kg / PNEU_RHO_ANR;
    const pneu_gas *g = &cy->params.gas;
    cy->energy_J = r.air_kg * g->R * g->T_supply * log(g->p_supply / g->p_atm);
    cy->cycle_air_kg = r.cycle_air_kg;
    cy->cycle_air_nl = 1e3 * r.cycle_air_kg / PNEU_RHO_ANR;
    cy->cycle_energy_J = r.cycle_air_kg * g->R * g->T_supply * log(g->p_supply / g->p_atm);
    cy->cycle_exhaust_kg = r.cycle_exhaust_kg;
  }
  for (size_t i = 0; !st && i < tr.rows; ++i) {
    const double *row = pneu_trace_row(&tr, i);
    cy->p1_max = fmax(cy->p1_max, row[PNEU_COL_P1]);
    cy->p2_max = fmax(cy->p2_max, row[PNEU_COL_P2]);
  }
  pneu_trace_free(&tr);
  return st;
}

pneu_status pneu_optimal(const pneu_params *p, const pneu_optimal_options *opt,
                         pneu_optimal_result *res, pneu_error *err) {
  memset(res, 0, sizeof *res);
  const pneu_optimal_options o = opt ? *opt : pneu_optimal_default_options();
  const double X = isnan(o.target) ? p->control.x_target : o.target;
  const double L = p->cylinder.stroke;
  res->target = X;
  res->accuracy = o.accuracy;
  if (!(o.accuracy > 0))
    return pneu_error_set(err, PNEU_ERANGE, "optimal: accuracy %g m must be > 0", o.accuracy);
  if (!(X > body_x_init(p) && X <= L))
    return pneu_error_set(err, PNEU_ERANGE,
                          "optimal: target %g m is outside the stroke: expected (%g, %g] m "
                          "(carriage.x_init, cylinder.stroke)",
                          X, body_x_init(p), L);
  if (o.method != PNEU_OPTIMAL_BANG && o.method != PNEU_OPTIMAL_DIRECT)
    return pneu_error_set(err, PNEU_EINVAL, "optimal: method %d: expected bang-bang or direct",
                          o.method);
  if (o.switches < 1 || o.switches > 4)
    return pneu_error_set(err, PNEU_EINVAL, "optimal: %d switches: expected 1 to 4",
                          o.switches);
  /* the direct method starts from the multi-switch command: the one asked (switches 2..4),
   * else the fastest positioned of 2, 3 and 4 switches (the direct optimum is local: the
   * two-switch start leads to a slower one than the three-switch start, docs/optimal.md §3a) */
  const int tryall = o.method == PNEU_OPTIMAL_DIRECT && o.switches < 2;
  res->switches = tryall ? 2 : o.switches;
  for (int k = 0; k < 4; ++k) res->t_multi_tried[k] = NAN;
  if (p->control.level != PNEU_LEVEL_PROGRAM)
    return pneu_error_set(err, PNEU_ECONSIST,
                          "optimal: control.level must be program (the proportional Р2)");
  int aux = 0; /* runs besides the searches' own */
  pneu_status st = search_afe(p, X, o.accuracy, res, err);
  if (!st) st = peaks(&res->afe, &aux, err);
  if (!st) sensitivities(&res->afe, X, &aux);
  if (!st && o.pmp) pmp_check(res, &aux);
  if (!st && tryall) st = search_multi_best(res, X, o.accuracy, &aux, err);
  else if (!st && res->switches > 1)
    st = search_multi(res, X, o.accuracy, res->switches, &aux, err);
  if (!st && res->switches > 1) {
    if (!st) st = peaks(&res->multi, &aux, err);
    if (!st) sensitivities(&res->multi, X, &aux);
  }
  if (!st && o.method == PNEU_OPTIMAL_DIRECT) {
    st = pneu_optimal_direct_search(res, err);
    pneu_optimal_cycle *cy = &res->direct_cycle;
    if (!st && res->direct.feasible) {
      st = cycle_of(cy, X, o.accuracy, &aux, err);
      cy->t_switch = res->direct.t0;
      if (!st) st = peaks(cy, &aux, err);
      if (!st) sensitivities(cy, X, &aux);
    }
  }
  if (!st && o.tune_abcde) {
    st = tune_abcde(p, X, o.accuracy, res, err);
    if (!st) st = peaks(&res->abcde, &aux, err);
    if (!st) sensitivities(&res->abcde, X, &aux);
  }
  res->cycles = res->evals + res->abcde_evals + res->multi_evals + res->direct.cycles + aux;
  return st;
}
