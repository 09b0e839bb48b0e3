/*
 * The pressure regulator, the quick-exhaust valve and the pilot-operated check valve
 * (src/circuit/regulator.c, quickexhaust.c, pilotcheck.c on lift.c) on tests/data/lifts.json
 * (examples/paper.json with chambers of their own: REG set to 2 bar on VR with a leak, QE
 * between QP and QA fed by the 3/2 valve V5, PC filling PL from QP, piloted by QA):
 *  - regulator_closed_form: at VR 1 bar gauge its path P_A passes u·G_ISO with u = g/(g + p_band),
 *    g = p_set - (p_VR - p_a) (u = 5/6), A_R nothing; at 2.1 bar (the dead band between p_set and
 *    p_set + dp_relief) both exactly 0; at 2.6 bar A_R passes u = 4/6 of its ISO 6358 flow to
 *    the atmosphere (relative 1e-9);
 *  - regulator_steady: VR settles where the regulator's inflow equals the leak, the root of
 *    u(p)·G_PA(p) = G_leak(p) found by bisection on the closed forms, within 1 Pa;
 *  - quick_exhaust: V5 fills QP, QE's P_A opens once p_QP - p_QA > p_cr (1 Pa) and fills QA;
 *    when V5 vents QP, A_R opens where p_QA - p_QP = p_cr (1 Pa at the located event) and
 *    exhausts QA until it shuts at the same difference (QA left at p_QP + p_cr); the first
 *    events of each kind in that order;
 *  - pilot_check: PC fills PL from QP; its pilot QA unlocks it and locks it again at 2 bar gauge
 *    (1 Pa at the located events), after which PL holds its pressure (1e-3 Pa) more than 3 bar
 *    above its vented inlet;
 *  - solvers_agree: BDF and RK45 over the cycle: the stop within 0.1 mm, every chamber's final
 *    pressure within 1e-3 relative, the parts' events within 1e-4 s;
 *  - jacobian: the columns of p_QP, p_QA and p_VR of the analytic Jacobian, with QE's P_A and
 *    REG's P_A open, against central differences (relative 1e-6).
 */
#include "parts_util.h"

static void load(pneu_params *p) { load_test_data(p, "lifts.json"); }

static const double RHO0 = 1.185, T0 = 293.15, B = 0.3;

static double iso(double C, double pu, double Tu, double pd) {
  const double r = pd / pu;
  const double psi = r <= B ? 1.0 : sqrt(1.0 - pow((r - B) / (1.0 - B), 2));
  return C * RHO0 * pu * sqrt(T0 / Tu) * psi;
}

/* the paths' modes from the signs of their indicators at y (as the solver would hold them) */
static void modes_at(pneu_circuit *c, const double *y) {
  for (int k = 0; k < c->nlifts; ++k) c->m.lift.open[k] = pneu_lift_g(c, k, y) > 0;
}

static void regulator_closed_form(void **state) {
  (void)state;
  pneu_params p;
  load(&p);
  double y[PNEU_MAX_STATES];
  pneu_circuit *c = new_circuit(&p, y);
  const int iv = ip(c, "VR"), kpa = edge(c, "REG_PA"), kar = edge(c, "REG_AR");
  const double pa = c->p_amb, ps = p.gas.p_supply;
  static const double gauge[3] = {1e5, 2.1e5, 2.6e5};
  for (int j = 0; j < 3; ++j) {
    y[iv] = pa + gauge[j];
    modes_at(c, y);
    pneu_eval e;
    pneu_circuit_eval(c, y, &e);
    const double g_in = 2e5 - gauge[j], g_out = gauge[j] - 2.2e5;
    const double Tin = e.T[c->net.edge[kpa].a], Tout = e.T[c->net.edge[kar].a];
    const double want_in = g_in > 0 ? g_in / (g_in + 2e4) * iso(1e-8, ps, Tin, y[iv]) : 0.0;
    const double want_out = g_out > 0 ? g_out / (g_out + 2e4) * iso(1e-8, y[iv], Tout, pa) : 0.0;
    print_message("VR at %.1f bar gauge: P_A %.9g kg/s (closed form %.9g), A_R %.9g (%.9g)\n",
                  gauge[j] / 1e5, e.G[kpa], want_in, e.G[kar], want_out);
    if (want_in > 0) assert_rel(e.G[kpa], want_in, 1e-9); else assert_true(e.G[kpa] == 0.0);
    if (want_out > 0) assert_rel(e.G[kar], want_out, 1e-9); else assert_true(e.G[kar] == 0.0);
  }
  y[iv] = pa + 1e5;
  modes_at(c, y);
  assert_rel(pneu_circuit_opening(c, y, kpa).u, 5.0 / 6.0, 1e-12);
  test_free(c);
}

static void regulator_steady(void **state) {
  (void)state;
  pneu_params p;
  load(&p);
  pneu_circuit *c;
  double *y;
  pneu_sim *s = start_sim(&p, &c, &y);
  double t = 0.0;
  step_to(s, &t, 0.3, NULL, NULL);
  const int iv = ip(c, "VR"), kpa = edge(c, "REG_PA");
  pneu_eval e;
  pneu_circuit_eval(c, y, &e);
  const double pa = c->p_amb, ps = p.gas.p_supply, Ts = e.T[c->net.edge[kpa].a],
               Tv = e.T[c->net.edge[kpa].b];
  double lo = pa, hi = pa + 2e5; /* the inflow falls from its largest to 0 over it */
  for (int it = 0; it < 200; ++it) {
    const double m = 0.5 * (lo + hi), g = 2e5 - (m - pa);
    const double f = g / (g + 2e4) * iso(1e-8, ps, Ts, m) - iso(5e-10, m, Tv, pa);
    if (f > 0) lo = m; else hi = m;
  }
  print_message("VR at t = %.2f s: %.4f Pa; u(p) G_PA = G_leak at %.4f Pa\n", t, y[iv], lo);
  assert_true(fabs(y[iv] - lo) < 1.0);
  pneu_sim_destroy(s);
}

typedef struct qe_watch {
  const pneu_circuit *c;
  const double *y;
  int iP, iA, n;
  char what[8][64];
  double t[8], dp[8];
} qe_watch;

static void on_event(void *ud, const pneu_event *ev) {
  qe_watch *w = ud;
  if (w->n < 8 && (strncmp(ev->what, "QE.", 3) == 0 || strncmp(ev->what, "V5:", 3) == 0)) {
    snprintf(w->what[w->n], sizeof w->what[0], "%s", ev->what);
    w->t[w->n] = ev->t;
    w->dp[w->n] = w->y[w->iA] - w->y[w->iP];
    ++w->n;
  }
}

static void quick_exhaust(void **state) {
  (void)state;
  pneu_params p;
  load(&p);
  pneu_circuit *c;
  double *y;
  pneu_sim *s = start_sim(&p, &c, &y);
  qe_watch w = {.c = c, .y = y, .iP = ip(c, "QP"), .iA = ip(c, "QA")};
  double t = 0.0;
  step_to(s, &t, 0.5, on_event, &w);
  for (int i = 0; i < w.n; ++i)
    print_message("%-16s at %.9f s, p_QA - p_QP = %.4f Pa\n", w.what[i], w.t[i], w.dp[i]);
  /* the first of each, in this order (a filled QA approaches p_QP - p_cr, the root of P_A's
   * indicator, from above: the solver may locate it there, where the flow is 0 either way) */
  static const char *const order[] = {"V5: actuated", "QE.P_A opened", "V5: to rest",
                                      "QE.A_R opened", "QE.A_R shut"};
  int at[5];
  for (int k = 0; k < 5; ++k) {
    at[k] = -1;
    for (int i = 0; i < w.n && at[k] < 0; ++i)
      if (strcmp(w.what[i], order[k]) == 0) at[k] = i;
    assert_true(at[k] >= 0);
    if (k) assert_true(at[k] > at[k - 1]);
  }
  assert_true(fabs(w.dp[at[1]] + 2e4) < 1.0); /* opened at p_QP - p_QA = p_cr */
  assert_true(fabs(w.dp[at[3]] - 2e4) < 1.0); /* the exhaust at p_QA - p_QP = p_cr ... */
  assert_true(fabs(w.dp[at[4]] - 2e4) < 1.0); /* ... until it shuts there */
  /* left at p_QP + p_cr: QP's last pascals vent after A_R shut, with A_R's indicator masked
   * at its root by the restart (the solver reports no crossing away from an exact zero), so
   * a few Pa more */
  print_message("QA - QP at the end: %.4f Pa\n", y[w.iA] - y[w.iP]);
  assert_true(fabs(y[w.iA] - y[w.iP] - 2e4) < 10.0);
  assert_true(y[w.iP] - c->p_amb < 1.0); /* QP vented */
  pneu_sim_destroy(s);
}

typedef struct pc_watch {
  const pneu_circuit *c;
  const double *y;
  int iX, iL;
  double t_open, x_open, t_shut, x_shut, l_shut;
  int check_opened;
} pc_watch;

static void on_pc(void *ud, const pneu_event *ev) {
  pc_watch *w = ud;
  if (strcmp(ev->what, "PC.pilot opened") == 0 && w->t_open < 0) {
    w->t_open = ev->t;
    w->x_open = w->y[w->iX] - w->c->p_amb;
  }
  if (strcmp(ev->what, "PC.pilot shut") == 0 && w->t_shut < 0) {
    w->t_shut = ev->t;
    w->x_shut = w->y[w->iX] - w->c->p_amb;
    w->l_shut = w->y[w->iL];
  }
  if (strcmp(ev->what, "PC_in opened") == 0) w->check_opened = 1;
}

/* The pilot-operated check valve PC fills PL from QP through its check path; QA (its pilot)
 * unlocks it above 2 bar gauge while QP feeds QA; when V5 vents QP and QA, the pilot locks it
 * again at 2 bar gauge (1 Pa at the located events) and PL holds its pressure (within 1e-3 Pa
 * to 0.6 s) more than 3 bar above its vented inlet. */
static void pilot_check(void **state) {
  (void)state;
  pneu_params p;
  load(&p);
  pneu_circuit *c;
  double *y;
  pneu_sim *s = start_sim(&p, &c, &y);
  pc_watch w = {c, y, ip(c, "QA"), ip(c, "PL"), -1.0, 0.0, -1.0, 0.0, 0.0, 0};
  double t = 0.0;
  step_to(s, &t, 0.6, on_pc, &w);
  print_message("PC unlocked at %.9f s (pilot %.4f Pa gauge), locked at %.9f s (%.4f Pa), PL "
                "%.4f Pa then, %.4f Pa at %.2f s, its inlet QP %.4f Pa\n",
                w.t_open, w.x_open, w.t_shut, w.x_shut, w.l_shut, y[w.iL], t, y[ip(c, "QP")]);
  assert_true(w.check_opened);
  assert_true(w.t_open > 0 && w.t_shut > w.t_open);
  assert_true(fabs(w.x_open - 2e5) < 1.0);
  assert_true(fabs(w.x_shut - 2e5) < 1.0);
  assert_true(fabs(y[w.iL] - w.l_shut) < 1e-3);
  assert_true(y[w.iL] - y[ip(c, "QP")] > 3e5);
  pneu_sim_destroy(s);
}

static void jacobian(void **state) {
  (void)state;
  pneu_params p;
  load(&p);
  double y[PNEU_MAX_STATES];
  pneu_circuit *c = new_circuit(&p, y);
  const int idx[3] = {ip(c, "QP"), ip(c, "QA"), ip(c, "VR")};
  y[idx[0]] = 4e5;
  y[idx[1]] = 3e5;
  y[idx[2]] = c->p_amb + 1.5e5;
  modes_at(c, y);
  jacobian_columns(c, 0.01, y, idx, 3);
  test_free(c);
}

/* BDF and RK45 on the whole cycle: the carriage's stop within 0.1 mm, each chamber's final
 * pressure within 1e-3 relative, and the parts' events within 1e-4 s. */
static void solvers_agree(void **state) {
  (void)state;
  pneu_params p;
  load(&p);
  static const char *const evs[] = {"QE.A_R opened", "PC.pilot opened", "PC.pilot shut",
                                    "V5: to rest"};
  solvers_agree_on(&p, evs, sizeof evs / sizeof evs[0]);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(solvers_agree),
      cmocka_unit_test(regulator_closed_form),
      cmocka_unit_test(regulator_steady),
      cmocka_unit_test(quick_exhaust),
      cmocka_unit_test(pilot_check),
      cmocka_unit_test(jacobian),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
