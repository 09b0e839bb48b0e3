/*
 * The directional valves (src/circuit/dirvalve.c, dirvalve_switch.c) on tests/data/dirvalve.json
 * (examples/paper.json with four valves on chambers of their own beside the article's drive):
 *  - iso6358_three_ratios: each path of the 5/2 V1 at full opening (s = 1 or s = 0) gives the
 *    ISO 6358 closed form G = u·C·ρ0·p_u·sqrt(T0/T_u)·ψ(r) at three pressure ratios, choked
 *    (r = 0.2 < b) and subsonic (r = 0.5, 0.9), relative 1e-6; the path given by its nominal flow
 *    (qn 600 l/min) passes ρ0·qn·sqrt(T0/T_u) at the nominal 7.01325 -> 6.01325 bar; half way
 *    (s = 0.4) each path passes u = s or 1 - s of its full flow, the shut ones exactly 0;
 *  - centres: the 5/3 V2's paths at s = +0.7 (side a), -0.7 (side b) and 0 for each centre
 *    (closed, exhaust, pressure) against the table of dirvalve.c (1e-15);
 *  - response_5_2: V1, energised at t = 0 with t_d = 4 ms, T_v = 3 ms: s = 0 until t_d (its
 *    event "V1: actuated" located at 4 ms within 1e-9 s), then 1 - exp(-(t - t_d)/T_v) within
 *    2e-5 (the solver's tolerances), and 90 % at t_d + T_v ln 10 within 2e-5;
 *  - commands_5_3_and_detent: V2 (5/3, a on the PLC's fast drain, b on its brake command) and
 *    V4 (5/2 with detent on the same commands) switch t_d after the PLC's commands A, B and D
 *    (1e-9 s): V2 to a, to the centre, to b (from the centre it crosses none);
 *    V4 actuated at A, holding at B (no event), to rest at D;
 *  - through_centre: V2 at a commanded straight to b at 20 ms leaves t_d later from s_0 and
 *    crosses its centre T_v ln(1 + s_0) after that (the located root, within 1e-6 s); its side
 *    b's path is shut before and open after;
 *  - pilot: the 3/2 V3 piloted by chamber VA switches t_d = 2 ms after VA's gauge pressure
 *    crosses p_pilot = 2 bar, where VA's pressure is p_a + 2 bar within 1 Pa (the located root);
 *  - solvers_agree: BDF and RK45 over the cycle: the stop within 0.1 mm, every chamber's final
 *    pressure within 1e-3 relative, the parts' events within 1e-4 s;
 *  - jacobian: the analytic Jacobian's column of V1's spool state and its diagonal against
 *    central differences of the right-hand side (relative 1e-6).
 */
#include "parts_util.h"

static void load(pneu_params *p) { load_test_data(p, "dirvalve.json"); }

static void set(pneu_params *p, const char *kv) {
  pneu_error err;
  if (pneu_params_set(p, kv, &err)) fail_msg("%s", err.message);
}

static const double RHO0 = 1.185, T0 = 293.15;

/* ISO 6358 closed form at opening u. */
static double iso(double u, double C, double b, double pu, double Tu, double pd) {
  const double r = pd / pu;
  const double psi = r <= b ? 1.0 : sqrt(1.0 - pow((r - b) / (1.0 - b), 2));
  return u * C * RHO0 * pu * sqrt(T0 / Tu) * psi;
}

static void iso6358_three_ratios(void **state) {
  (void)state;
  pneu_params p;
  load(&p);
  double y[PNEU_MAX_STATES];
  pneu_circuit *c = new_circuit(&p, y);
  const int is = state_of(c, "s_V1"), iA = ip(c, "VA"), iB = ip(c, "VB");
  const double ps = p.gas.p_supply, pa = p.gas.p_atm;
  const struct {
    const char *path;
    double C, b;
    int actuated; /* open at s = 1 (else at s = 0) */
    int filling;  /* from the supply into the chamber (else the chamber to the atmosphere) */
    int chamber;
  } paths[] = {{"V1_PA", 2.5e-8, 0.3, 1, 1, 0},
               {"V1_AR", 3e-8, 0.25, 0, 0, 0},
               {"V1_BS", 3e-8, 0.4, 1, 0, 1}};
  static const double ratios[3] = {0.2, 0.5, 0.9};
  for (size_t k = 0; k < sizeof paths / sizeof paths[0]; ++k)
    for (int j = 0; j < 3; ++j) {
      const int ich = paths[k].chamber ? iB : iA;
      const double pch = paths[k].filling ? ratios[j] * ps : pa / ratios[j];
      y[ich] = pch;
      pneu_eval e;
      for (int s = 0; s <= 1; ++s) {
        y[is] = s;
        pneu_circuit_eval(c, y, &e);
        const int ke = edge(c, paths[k].path);
        const double pu = paths[k].filling ? ps : pch, pd = paths[k].filling ? pch : pa;
        const double Tu = e.T[c->net.edge[ke].a];
        const int open = s == paths[k].actuated;
        const double want = open ? iso(1.0, paths[k].C, paths[k].b, pu, Tu, pd) : 0.0;
        print_message("%s s=%d r=%.2f: G %.9g kg/s, closed form %.9g\n", paths[k].path, s,
                      pd / pu, e.G[ke], want);
        if (open)
          assert_rel(e.G[ke], want, 1e-6);
        else
          assert_true(e.G[ke] == 0.0);
        y[is] = 0.4; /* part way: u = s or 1 - s */
        pneu_circuit_eval(c, y, &e);
        const double u = paths[k].actuated ? 0.4 : 0.6;
        assert_rel(e.G[ke], iso(u, paths[k].C, paths[k].b, pu, Tu, pd), 1e-6);
      }
    }
  test_free(c);
  /* qn: the nominal flow at the nominal pressures 7.01325 -> 6.01325 bar (V1_PB at rest) */
  set(&p, "gas.p_supply=7.01325bar");
  c = test_malloc(sizeof *c);
  pneu_circuit_init(c, &p);
  pneu_circuit_initial(c, y);
  y[state_of(c, "s_V1")] = 0.0;
  y[ip(c, "VB")] = 6.01325e5;
  pneu_eval e;
  pneu_circuit_eval(c, y, &e);
  const int kb = edge(c, "V1_PB");
  const double qn = 0.01, Tu = e.T[c->net.edge[kb].a]; /* 600 l/min */
  print_message("V1_PB (qn 600 l/min) at 7 -> 6 bar: %.9g kg/s, rho0 qn %.9g\n", e.G[kb],
                RHO0 * qn * sqrt(T0 / Tu));
  assert_rel(e.G[kb], RHO0 * qn * sqrt(T0 / Tu), 1e-6);
  test_free(c);
}

static void centres(void **state) {
  (void)state;
  static const char *const names[3] = {"closed", "exhaust", "pressure"};
  /* P_A, B_S, P_B, A_R at s = +0.7 (side a), -0.7 (side b), 0 (centre): dirvalve.c's table */
  static const double want[3][3][4] = {
      {{0.7, 0.7, 0, 0}, {0, 0, 0.7, 0.7}, {0, 0, 0, 0}},
      {{0.7, 1, 0, 0.3}, {0, 0.3, 0.7, 1}, {0, 1, 0, 1}},
      {{1, 0.7, 0.3, 0}, {0.3, 0, 1, 0.7}, {1, 0, 1, 0}}};
  static const char *const paths[4] = {"V2_PA", "V2_BS", "V2_PB", "V2_AR"};
  static const double s[3] = {0.7, -0.7, 0.0};
  for (int cen = 0; cen < 3; ++cen) {
    pneu_params p;
    load(&p);
    char kv[64];
    snprintf(kv, sizeof kv, "netlist.V2.centre=%s", names[cen]);
    set(&p, kv);
    pneu_circuit *c = test_malloc(sizeof *c);
    pneu_circuit_init(c, &p);
    double y[PNEU_MAX_STATES];
    pneu_circuit_initial(c, y);
    const int is = state_of(c, "s_V2");
    int v2 = -1;
    for (int k = 0; k < c->ndirvalves; ++k)
      if (strcmp(c->dirvalve[k].name, "V2") == 0) v2 = k;
    assert_true(v2 >= 0);
    for (int j = 0; j < 3; ++j) {
      y[is] = s[j];
      c->m.dv[v2].side = s[j] > 0 ? 1 : s[j] < 0 ? -1 : 0;
      for (int k = 0; k < 4; ++k) {
        const pneu_opening o = pneu_circuit_opening(c, y, edge(c, paths[k]));
        print_message("%s centre, s = %+.1f: %s u = %g\n", names[cen], s[j], paths[k], o.u);
        assert_true(fabs(o.u - want[cen][j][k]) < 1e-15);
      }
    }
    test_free(c);
  }
}

static void response_5_2(void **state) {
  (void)state;
  pneu_params p;
  load(&p);
  const double td = 0.004, tv = 0.003, t90 = td + tv * log(10.0);
  pneu_circuit *c;
  double *y;
  pneu_sim *s = start_sim(&p, &c, &y);
  const int is = state_of(c, "s_V1");
  double t = 0.0, worst = 0.0;
  for (int k = 1; k <= 40; ++k) {
    const double tout = k == 20 ? t90 : 5e-4 * k;
    step_to(s, &t, tout, NULL, NULL);
    const double want = t <= td ? 0.0 : 1.0 - exp(-(t - td) / tv);
    worst = fmax(worst, fabs(y[is] - want));
    assert_true(fabs(y[is] - want) < 2e-5);
    if (k == 20) {
      print_message("V1 at t_d + T_v ln 10 = %.6f s: s = %.7f\n", t, y[is]);
      assert_true(fabs(y[is] - 0.9) < 2e-5);
    }
  }
  print_message("V1's opening against 1 - exp(-(t - %g)/%g): worst %.3g\n", td, tv, worst);
  pneu_sim_destroy(s);
  pneu_trace tr;
  pneu_result r;
  run_cycle(&p, &tr, &r);
  int col = -1; /* its trace column s_V1: 0 until t_d, 1 - exp(-(t - t_d)/T_v) after */
  for (int j = 0; j < pneu_trace_ncols(&tr); ++j)
    if (strcmp(tr.cols[j].name, "s_V1") == 0) col = j;
  assert_true(col >= 0);
  for (size_t i = 0; i < tr.rows; ++i) {
    const double *row = tr.data + i * (size_t)pneu_trace_ncols(&tr), tt = row[PNEU_COL_TIME];
    assert_true(fabs(row[col] - (tt <= td ? 0.0 : 1.0 - exp(-(tt - td) / tv))) < 2e-5);
  }
  const pneu_event *ev = find_event(&tr, "V1: actuated", 0);
  assert_non_null(ev);
  print_message("V1: actuated at %.12f s\n", ev->t);
  assert_true(fabs(ev->t - td) < 1e-9);
  pneu_trace_free(&tr);
}

static void after(const pneu_trace *tr, const char *cmd, const char *what, double td) {
  const pneu_event *a = find_event(tr, cmd, 0), *b = find_event(tr, what, 0);
  assert_non_null(a);
  if (!b) fail_msg("no event %s", what);
  print_message("%-28s %.9f s -> %-28s %.9f s\n", cmd, a->t, what, b->t);
  assert_true(fabs(b->t - a->t - td) < 1e-9);
}

static void commands_5_3_and_detent(void **state) {
  (void)state;
  pneu_params p;
  load(&p);
  pneu_trace tr;
  pneu_result r;
  run_cycle(&p, &tr, &r);
  after(&tr, "A: start", "V2: to a", 0.004);
  after(&tr, "B: slow down", "V2: to centre", 0.004);
  after(&tr, "D: brake commanded", "V2: to b", 0.004);
  /* from the centre (s decayed to nothing) it crosses no centre on its way to b */
  assert_null(find_event(&tr, "V2: spool through the centre", 0));
  after(&tr, "A: start", "V4: actuated", 0.004);
  after(&tr, "D: brake commanded", "V4: to rest", 0.004);
  assert_null(find_event(&tr, "V4: actuated", 1)); /* the detent holds at B */
  assert_null(find_event(&tr, "V4: to rest", 1));
  pneu_trace_free(&tr);
}

typedef struct centre_watch {
  const double *y;
  int is;
  double t_b, s_b, t_mid;
} centre_watch;

static void on_centre(void *ud, const pneu_event *ev) {
  centre_watch *w = ud;
  if (strcmp(ev->what, "V2: to b") == 0) {
    w->t_b = ev->t;
    w->s_b = w->y[w->is];
  }
  if (strcmp(ev->what, "V2: spool through the centre") == 0) w->t_mid = ev->t;
}

/* V2 at a (its solenoid a on since the start) commanded straight to b at 20 ms: its spool
 * leaves at 24 ms from s_0 and crosses the centre at T_v ln(1 + s_0) later, where
 * s = -1 + (1 + s_0)·exp(-Δ/T_v) = 0; the paths of side b open only from there. */
static void through_centre(void **state) {
  (void)state;
  pneu_params p;
  load(&p);
  pneu_circuit *c;
  double *y;
  pneu_sim *s = start_sim(&p, &c, &y);
  double t = 0.0;
  step_to(s, &t, 0.02, NULL, NULL);
  *pneu_plc_output_field(&c->m.plc, PNEU_PLC_OUT_DRAIN_FAST) = 0; /* solenoid a off ... */
  *pneu_plc_output_field(&c->m.plc, PNEU_PLC_OUT_BRAKE) = 1;      /* ... b on */
  pneu_event ev[PNEU_MAX_EVENTS_PER_STEP];
  (void)pneu_circuit_settle(c, t, y, ev, 0);
  pneu_error err;
  assert_int_equal(pneu_sim_step_restart(s, t, 0, &err), PNEU_OK);
  centre_watch w = {y, state_of(c, "s_V2"), -1.0, 0.0, -1.0};
  const int kpb = edge(c, "V2_PB");
  step_to(s, &t, 0.0245, on_centre, &w);
  assert_true(pneu_circuit_opening(c, y, kpb).u == 0.0); /* still on side a */
  step_to(s, &t, 0.04, on_centre, &w);
  const double want = w.t_b + 0.003 * log(1.0 + w.s_b);
  print_message("V2 to b at %.9f s from s = %.6f: through the centre at %.9f s, closed form "
                "%.9f s\n", w.t_b, w.s_b, w.t_mid, want);
  assert_true(fabs(w.t_b - 0.024) < 1e-9);
  assert_true(fabs(w.t_mid - want) < 1e-6);
  assert_true(pneu_circuit_opening(c, y, kpb).u > 0.99); /* side b open */
  pneu_sim_destroy(s);
}

typedef struct pilot_watch {
  const pneu_circuit *c;
  const double *y;
  int iA;
  double t_on, p_on, t_switch;
} pilot_watch;

static void on_pilot(void *ud, const pneu_event *ev) {
  pilot_watch *w = ud;
  if (strcmp(ev->what, "V3: pilot a on") == 0 && w->t_on < 0) {
    w->t_on = ev->t;
    w->p_on = w->y[w->iA];
  }
  if (strcmp(ev->what, "V3: actuated") == 0 && w->t_switch < 0) w->t_switch = ev->t;
}

static void pilot(void **state) {
  (void)state;
  pneu_params p;
  load(&p);
  pneu_circuit *c;
  double *y;
  pneu_sim *s = start_sim(&p, &c, &y);
  pilot_watch w = {c, y, ip(c, "VA"), -1.0, 0.0, -1.0};
  double t = 0.0;
  step_to(s, &t, 0.05, on_pilot, &w);
  print_message("V3's pilot on at %.9f s: VA %.3f Pa, p_a + 2 bar %.3f Pa; switched at %.9f s\n",
                w.t_on, w.p_on, c->p_amb + 2e5, w.t_switch);
  assert_true(w.t_on > 0.004); /* VA fills once V1 opens */
  assert_true(fabs(w.p_on - c->p_amb - 2e5) < 1.0);
  assert_true(fabs(w.t_switch - w.t_on - 0.002) < 1e-9);
  assert_true(y[state_of(c, "s_V3")] == 1.0); /* a step (T_v = 0) */
  pneu_sim_destroy(s);
}

static void jacobian(void **state) {
  (void)state;
  pneu_params p;
  load(&p);
  double y[PNEU_MAX_STATES];
  pneu_circuit *c = new_circuit(&p, y);
  const int idx[3] = {ip(c, "VA"), ip(c, "VB"), state_of(c, "s_V1")};
  y[idx[2]] = 0.4;
  y[idx[0]] = 3e5;
  y[idx[1]] = 4e5;
  c->m.dv[0].target = 1;
  jacobian_columns(c, 0.01, y, idx, 3);
  test_free(c);
}

/* BDF and RK45 on the whole cycle: the carriage's stop within 0.1 mm, each chamber's final
 * pressure within 1e-3 relative, and the parts' events within 1e-4 s. */
static void solvers_agree(void **state) {
  (void)state;
  pneu_params p;
  load(&p);
  static const char *const evs[] = {"V1: actuated", "V2: to a",     "V2: to centre",
                                    "V2: to b",     "V3: actuated", "V4: to rest"};
  solvers_agree_on(&p, evs, sizeof evs / sizeof evs[0]);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(solvers_agree),
      cmocka_unit_test(iso6358_three_ratios), cmocka_unit_test(centres),
      cmocka_unit_test(response_5_2),        cmocka_unit_test(commands_5_3_and_detent),
      cmocka_unit_test(through_centre),      cmocka_unit_test(pilot),
      cmocka_unit_test(jacobian),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
