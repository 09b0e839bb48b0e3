/*
 * Tests of the analytic Jacobian (src/circuit/jacobian.c) against central finite differences.
 *
 * 1. pneu_flow_partials against central differences of pneu_flow: every law, both directions,
 *    laminar and turbulent zones, choked and subsonic, with and without the temperature factor.
 *    Tolerance: |analytic - fd| <= 1e-6·|fd| + 1e-9·(|G|/h-scale), h = 1e-6 of the variable.
 * 2. pneu_circuit_jacobian against central differences of pneu_circuit_rhs at several states in
 *    every mode of interest: program and circuit level, pressure- and spring-applied brake, the
 *    carriage slipping both ways, stuck and in end-stop contact, the PLC in phases A, B, C, D,
 *    spools at their stops and moving, the brake piston released, moving and clamping, the three
 *    flow laws, adiabatic and isothermal. The states keep every pressure ratio away from the
 *    laminar ratio and every position away from table breakpoints by much more than the
 *    difference step, so the difference quotient sees one smooth branch.
 *    Step h_j = 1e-6·scale_j (the state's typical magnitude). Entry (i, j) passes if
 *        |J_ij - FD_ij|·scale_j <= 1e-6·|J_ij|·scale_j + 1e-7·M_i,
 *    M_i = max_j |FD_ij|·scale_j the magnitude of row i (in units of ẏ_i): a relative error of
 *    1e-6 on every significant entry and 1e-7 of the row on the negligible ones.
 */
#include "pneudrive/pneudrive.h"
#include "test_util.h"

#include <string.h>

#include "circuit/circuit.h"
#include "circuit/jacobian.h"
#include "mech/body.h"
#include "pneudrive/pneudrive.h"

#define P_ATM_ 101325.0

/* ---- flow partials ------------------------------------------------------------------------ */

static pneu_gas air(void) {
  pneu_gas g;
  memset(&g, 0, sizeof g);
  g.R = 287.0;
  g.k = 1.4;
  g.T_supply = 293.0;
  g.p_supply = 6e5;
  g.p_atm = P_ATM_;
  g.thermal = PNEU_THERMAL_ADIABATIC;
  return g;
}

static pneu_restriction restriction(pneu_flow_law law) {
  pneu_restriction r;
  r.law = law;
  r.d = 1e-3;
  r.xi = 2.0;
  r.C = 1e-8;
  r.b = 0.3;
  r.cd = 0.8;
  r.r_lam = 0.999;
  return r;
}

static void check_partial(const char *what, double analytic, double fd, double G, double h) {
  const double tol = 1e-6 * fabs(fd) + 1e-9 * fabs(G) / h + 1e-30;
  if (!(fabs(analytic - fd) <= tol)) {
    print_error("%s: analytic %.10g, finite difference %.10g, |diff| %.3g > tol %.3g\n", what,
                analytic, fd, fabs(analytic - fd), tol);
    fail();
  }
}

static void check_flow_point(const pneu_restriction *r, const pneu_gas *g, double u, double pa,
                             double Ta, double pb, double Tb) {
  const pneu_flow_d d = pneu_flow_partials(r, g, u, pa, Ta, pb, Tb);
  const double G = pneu_flow(r, g, u, pa, Ta, pb, Tb);
  assert_rel(d.G, G, 1e-12);
  const double hp = 1e-6 * pa, hq = 1e-6 * pb, hT = 1e-6 * Ta, hU = 1e-6 * u;
  check_partial("dG/dpa", d.dpa,
                (pneu_flow(r, g, u, pa + hp, Ta, pb, Tb) - pneu_flow(r, g, u, pa - hp, Ta, pb, Tb)) /
                    (2 * hp), G, hp);
  check_partial("dG/dpb", d.dpb,
                (pneu_flow(r, g, u, pa, Ta, pb + hq, Tb) - pneu_flow(r, g, u, pa, Ta, pb - hq, Tb)) /
                    (2 * hq), G, hq);
  check_partial("dG/dTa", d.dTa,
                (pneu_flow(r, g, u, pa, Ta + hT, pb, Tb) - pneu_flow(r, g, u, pa, Ta - hT, pb, Tb)) /
                    (2 * hT), G, hT);
  check_partial("dG/dTb", d.dTb,
                (pneu_flow(r, g, u, pa, Ta, pb, Tb + hT) - pneu_flow(r, g, u, pa, Ta, pb, Tb - hT)) /
                    (2 * hT), G, hT);
  check_partial("dG/du", d.du,
                (pneu_flow(r, g, u + hU, pa, Ta, pb, Tb) - pneu_flow(r, g, u - hU, pa, Ta, pb, Tb)) /
                    (2 * hU), G, hU);
}

static void test_flow_partials(void **state) {
  (void)state;
  const pneu_flow_law laws[] = {PNEU_FLOW_QUADRATIC, PNEU_FLOW_ISO6358, PNEU_FLOW_NOZZLE};
  /* (p_up, p_down): choked / below b, subsonic, near-equal but turbulent, laminar */
  const double pairs[][2] = {{6e5, 1.01325e5}, {4e5, 2.9e5}, {3e5, 2.98e5}, {2e5, 1.9999e5},
                             {1.5e5, 1.4999e5}};
  for (int tf = 0; tf < 2; ++tf) {
    pneu_gas g = air();
    g.temp_factor = tf;
    for (size_t l = 0; l < sizeof laws / sizeof laws[0]; ++l) {
      const pneu_restriction r = restriction(laws[l]);
      for (size_t k = 0; k < sizeof pairs / sizeof pairs[0]; ++k) {
        check_flow_point(&r, &g, 0.7, pairs[k][0], 290.0, pairs[k][1], 250.0); /* forward */
        check_flow_point(&r, &g, 0.3, pairs[k][1], 250.0, pairs[k][0], 310.0); /* reverse */
      }
    }
  }
}

static void test_flow_partials_shut(void **state) {
  (void)state;
  const pneu_gas g = air();
  const pneu_restriction r = restriction(PNEU_FLOW_QUADRATIC);
  const pneu_flow_d d = pneu_flow_partials(&r, &g, 0.0, 6e5, 293, 1e5, 293);
  assert_close(d.G, 0.0, 0.0);
  assert_close(d.dpa, 0.0, 0.0);
  assert_close(d.du, 0.0, 0.0);
}

static void test_temperature_dp(void **state) {
  (void)state;
  pneu_gas g = air();
  for (double p = 0.5e5; p < 8e5; p += 0.75e5) {
    const double h = 1e-5 * p;
    const double fd = (pneu_gas_temperature(&g, p + h) - pneu_gas_temperature(&g, p - h)) / (2 * h);
    assert_rel(pneu_gas_temperature_dp(&g, p), fd, 1e-7);
  }
  g.thermal = PNEU_THERMAL_ISOTHERMAL;
  assert_close(pneu_gas_temperature_dp(&g, 3e5), 0.0, 0.0);
}

/* ---- circuit Jacobian --------------------------------------------------------------------- */

/* Compare the analytic Jacobian of c at y with central differences of pneu_circuit_rhs. */
static void check_jacobian(const pneu_circuit *c, const double *y, const char *label) {
  const int n = c->L.n;
  double J[PNEU_MAX_STATES * PNEU_MAX_STATES], FD[PNEU_MAX_STATES * PNEU_MAX_STATES];
  double yp[PNEU_MAX_STATES], ym[PNEU_MAX_STATES], fp[PNEU_MAX_STATES], fm[PNEU_MAX_STATES];
  pneu_circuit_jacobian(c, 0.0, y, J);
  for (int j = 0; j < n; ++j) {
    const double h = 1e-6 * c->scale[j];
    memcpy(yp, y, (size_t)n * sizeof *y);
    memcpy(ym, y, (size_t)n * sizeof *y);
    yp[j] += h;
    ym[j] -= h;
    pneu_circuit_rhs(c, 0.0, yp, fp);
    pneu_circuit_rhs(c, 0.0, ym, fm);
    for (int i = 0; i < n; ++i) FD[i * n + j] = (fp[i] - fm[i]) / (2 * h);
  }
  int bad = 0;
  for (int i = 0; i < n; ++i) {
    double M = 0.0;
    for (int j = 0; j < n; ++j) M = fmax(M, fabs(FD[i * n + j]) * c->scale[j]);
    for (int j = 0; j < n; ++j) {
      const double a = J[i * n + j], f = FD[i * n + j], s = c->scale[j];
      const double tol = 1e-6 * fabs(a) * s + 1e-7 * M;
      if (!(fabs(a - f) * s <= tol)) {
        print_error("%s: d(%sdot)/d(%s): analytic %.10g, finite difference %.10g, "
                    "|diff|·scale %.3g > tol %.3g\n",
                    label, c->state_name[i], c->state_name[j], a, f, fabs(a - f) * s, tol);
        bad = 1;
      }
    }
  }
  if (bad) fail();
}

/* A circuit from the defaults with the given level, brake type, flow law and thermal model. */
static void make_circuit(pneu_circuit *c, int level, int brake, pneu_flow_law law, int thermal,
                         int temp_factor) {
  pneu_params p;
  pneu_params_default(&p);
  p.control.level = level;
  p.brake.type = brake;
  p.gas.thermal = thermal;
  p.gas.temp_factor = temp_factor;
  pneu_restriction *rs[] = {&p.valve.supply,  &p.valve.drain_fast, &p.valve.drain_slow,
                            &p.valve.feed1,   &p.valve.nozzle1,    &p.valve.feed2,
                            &p.valve.nozzle2, &p.valve.brake_fill, &p.valve.brake_vent,
                            &p.valve.pilot};
  for (size_t i = 0; i < sizeof rs / sizeof rs[0]; ++i) rs[i]->law = law;
  pneu_error err;
  assert_int_equal(pneu_params_validate(&p, &err), PNEU_OK);
  pneu_circuit_init(c, &p);
  pneu_plc_start(&c->m.plc, level);
}

/* A state in the middle of a stroke: every chamber between atmosphere and supply. */
static void mid_state(const pneu_circuit *c, double *y, double x, double v) {
  const pneu_layout *L = &c->L;
  for (int i = 0; i < L->n; ++i) y[i] = 0.0;
  y[L->x] = x;
  y[L->v] = v;
  y[c->role_ip[PNEU_ROLE_SIDE1]] = 3.8e5;
  y[c->role_ip[PNEU_ROLE_SIDE2]] = 1.6e5;
  y[c->role_ip[PNEU_ROLE_SENSOR1]] = 2.1e5;
  y[c->role_ip[PNEU_ROLE_SENSOR2]] = 1.3e5;
  y[c->role_ip[PNEU_ROLE_BRAKE]] = 2.5e5;
  if (c->role_ip[PNEU_ROLE_PILOT] >= 0) y[c->role_ip[PNEU_ROLE_PILOT]] = 3.0e5;
  for (int i = 0; i < 4; ++i)
    if (L->xs[i] >= 0) {
      y[L->xs[i]] = (0.3 + 0.15 * i) * c->scale[L->xs[i]];
      y[L->vs[i]] = 0.05 * (i % 2 ? -1 : 1);
    }
  if (L->xt >= 0) {
    y[L->xt] = 0.4 * c->p.brake.gap;
    y[L->vt] = -0.02;
  }
}

static const pneu_flow_law all_laws[] = {PNEU_FLOW_QUADRATIC, PNEU_FLOW_ISO6358,
                                         PNEU_FLOW_NOZZLE};

static void test_program_level(void **state) {
  (void)state;
  double y[PNEU_MAX_STATES];
  for (size_t l = 0; l < 3; ++l)
    for (int th = 0; th < 2; ++th) {
      pneu_circuit c;
      make_circuit(&c, PNEU_LEVEL_PROGRAM, PNEU_BRAKE_PRESSURE, all_laws[l], th, 0);
      /* A: accelerating, flat part of both nozzle tables */
      c.m.body[0] = PNEU_BODY_SLIP_POS;
      mid_state(&c, y, 0.2, 0.9);
      check_jacobian(&c, y, "program A slip+");
      /* B: drain throttled, feed 2 open; nozzle 1 being covered (on a table slope) */
      pneu_plc_fire(&c.m.plc, PNEU_PLC_IND_SLOW, +1);
      mid_state(&c, y, 0.308, 0.7);
      check_jacobian(&c, y, "program B slip+ on nozzle-1 slope");
      /* D: brake commanded and engaged; nozzle 2 being covered */
      pneu_plc_fire(&c.m.plc, PNEU_PLC_IND_BRAKE, +1);
      c.m.alpha[0] = 1;
      mid_state(&c, y, 0.361, 0.07);
      check_jacobian(&c, y, "program D braked slip+");
      /* C: closed; moving backwards, brake released */
      pneu_plc_fire(&c.m.plc, PNEU_PLC_IND_CLOSE, +1);
      c.m.alpha[0] = 0;
      c.m.body[0] = PNEU_BODY_SLIP_NEG;
      mid_state(&c, y, 0.362, -0.05);
      check_jacobian(&c, y, "program C slip-");
      /* stuck */
      c.m.body[0] = PNEU_BODY_STICK;
      mid_state(&c, y, 0.362, 0.0);
      check_jacobian(&c, y, "program stick");
    }
}

/* The on/off valves' timing (src/circuit/valvetiming.c): the openings are states; the flows
 * depend on them (their factor's gradient) and a lagging opening on itself (-1/tau), the
 * stepper's ramp on nothing. Openings part-way, the targets set as after the delay. */
static void test_valve_timing(void **state) {
  (void)state;
  double y[PNEU_MAX_STATES];
  for (int r2 = 0; r2 < 2; ++r2) {
    pneu_params p;
    pneu_params_default(&p);
    p.control.valve.delay = 0.005;
    p.control.valve.tau = 0.003;
    p.control.valve.r2 = r2;
    pneu_error err;
    assert_int_equal(pneu_params_validate(&p, &err), PNEU_OK);
    pneu_circuit c;
    pneu_circuit_init(&c, &p);
    pneu_plc_start(&c.m.plc, PNEU_LEVEL_PROGRAM);
    assert_true(c.nvalves >= 3);
    c.m.body[0] = PNEU_BODY_SLIP_POS;
    mid_state(&c, y, 0.2, 0.9);
    for (int i = 0; i < c.nvalves; ++i) {
      const int k = c.valve_out[i];
      y[c.valve_state[k]] = 0.2 + 0.1 * i;
      c.m.valve.target[k] = i % 2;
      c.m.valve.dir[k] = c.valve_ramp[k] ? (i % 2 ? 1 : -1) : 0;
    }
    check_jacobian(&c, y, r2 ? "valve timing, stepper Р2" : "valve timing, solenoid Р2");
  }
}

static void test_program_end_stop_and_laminar(void **state) {
  (void)state;
  double y[PNEU_MAX_STATES];
  pneu_circuit c;
  make_circuit(&c, PNEU_LEVEL_PROGRAM, PNEU_BRAKE_PRESSURE, PNEU_FLOW_QUADRATIC, 0, 0);
  /* start: pressed against the low stop, chambers near atmosphere (laminar zone) */
  c.m.body[0] = PNEU_BODY_SLIP_POS;
  c.m.contact[0] = -1;
  mid_state(&c, y, -2e-5, 0.01);
  y[c.role_ip[PNEU_ROLE_SIDE1]] = 1.2e5;
  y[c.role_ip[PNEU_ROLE_SIDE2]] = P_ATM_ + 40.0; /* p_a/p2 = 0.9996 > r_lam: laminar */
  y[c.role_ip[PNEU_ROLE_SENSOR1]] = 1.1e5;
  y[c.role_ip[PNEU_ROLE_SENSOR2]] = 1.05e5;
  y[c.role_ip[PNEU_ROLE_BRAKE]] = P_ATM_ + 30.0;
  check_jacobian(&c, y, "program low stop, laminar drain");
  /* high stop */
  c.m.contact[0] = 1;
  mid_state(&c, y, 0.4 + 1e-5, 0.02);
  check_jacobian(&c, y, "program high stop");
  /* temperature factor switched off */
  make_circuit(&c, PNEU_LEVEL_PROGRAM, PNEU_BRAKE_PRESSURE, PNEU_FLOW_QUADRATIC, 0, 1);
  c.m.body[0] = PNEU_BODY_SLIP_POS;
  mid_state(&c, y, 0.2, 0.9);
  check_jacobian(&c, y, "program, no temperature factor");
}

static void test_spring_brake(void **state) {
  (void)state;
  double y[PNEU_MAX_STATES];
  for (size_t l = 0; l < 3; ++l) {
    pneu_circuit c;
    make_circuit(&c, PNEU_LEVEL_PROGRAM, PNEU_BRAKE_SPRING, all_laws[l], 0, 0);
    c.m.body[0] = PNEU_BODY_SLIP_POS;
    c.m.piston[0] = PNEU_BODY_AT_HI; /* released */
    mid_state(&c, y, 0.2, 0.9);
    y[c.role_ip[PNEU_ROLE_BRAKE]] = 5.5e5;
    check_jacobian(&c, y, "spring brake released");
    pneu_plc_fire(&c.m.plc, PNEU_PLC_IND_BRAKE, +1); /* D: P5 vented */
    c.m.piston[0] = PNEU_BODY_SLIP_NEG;
    mid_state(&c, y, 0.362, 0.05);
    check_jacobian(&c, y, "spring brake piston moving");
    c.m.piston[0] = PNEU_BODY_AT_LO; /* clamping: F_т = μ·(spring force - pressure force) */
    y[c.L.xt] = 0.0;
    y[c.L.vt] = 0.0;
    y[c.role_ip[PNEU_ROLE_BRAKE]] = 1.3e5;
    check_jacobian(&c, y, "spring brake clamping");
  }
}

static void test_circuit_level(void **state) {
  (void)state;
  double y[PNEU_MAX_STATES];
  for (size_t l = 0; l < 3; ++l)
    for (int brake = 0; brake < 2; ++brake) {
      pneu_circuit c;
      make_circuit(&c, PNEU_LEVEL_CIRCUIT, brake, all_laws[l], 0, 0);
      c.m.body[0] = PNEU_BODY_SLIP_POS;
      if (brake == PNEU_BRAKE_SPRING) c.m.piston[0] = PNEU_BODY_AT_HI;
      for (int i = 0; i < 4; ++i) c.m.spool[i] = i % 2 ? PNEU_BODY_SLIP_NEG : PNEU_BODY_SLIP_POS;
      mid_state(&c, y, 0.2, 0.9);
      check_jacobian(&c, y, "circuit, spools moving");
      for (int i = 0; i < 4; ++i) c.m.spool[i] = i < 2 ? PNEU_BODY_AT_HI : PNEU_BODY_AT_LO;
      check_jacobian(&c, y, "circuit, spools at stops");
      pneu_plc_fire(&c.m.plc, PNEU_PLC_IND_SLOW, +1);
      pneu_plc_fire(&c.m.plc, PNEU_PLC_IND_BRAKE, +1);
      c.m.spool[2] = PNEU_BODY_STICK;
      c.m.spool[3] = PNEU_BODY_SLIP_POS;
      c.m.alpha[0] = 1;
      mid_state(&c, y, 0.361, 0.07);
      check_jacobian(&c, y, "circuit, braking");
    }
}

/* A netlist from a file (examples/paper_mufflers.json): extra chambers, mufflers and the
 * throttles with check valves, their check valves closed and open. */
static void test_netlist_check_valves(void **state) {
  (void)state;
  double y[PNEU_MAX_STATES];
  pneu_params p;
  load_example(&p, "paper_mufflers.json");
  pneu_circuit c;
  pneu_circuit_init(&c, &p);
  pneu_plc_start(&c.m.plc, p.control.level);
  c.m.body[0] = PNEU_BODY_SLIP_POS;
  mid_state(&c, y, 0.2, 0.9);
  const double pr[] = {3.1e5, 1.9e5, 2.6e5, 1.4e5};
  int j = 0;
  for (int i = 0; i < c.net.nnodes; ++i) {
    const pneu_node *nd = &c.net.node[i];
    if (nd->kind == PNEU_NODE_CHAMBER && y[nd->ch.ip] == 0.0) y[nd->ch.ip] = pr[j++ % 4];
  }
  check_jacobian(&c, y, "netlist, check valves closed");
  for (int k = 0; k < c.net.nedges; ++k) c.m.edge[k] = 1;
  /* S1 above P1 by more than the cracking pressure: ДР1's check valve passing */
  y[c.net.node[pneu_net_find_node(&c.net, "S1")].ch.ip] = 4.5e5;
  check_jacobian(&c, y, "netlist, check valves open");
}

/* The proportional Р2 (examples/afe.json): the ports' openings depend on the spool state u;
 * checked on both sides of the centre and on the ramp (du/dt = ±r does not depend on y). */
static void test_proportional_valve(void **state) {
  (void)state;
  double y[PNEU_MAX_STATES];
  pneu_params p;
  load_example(&p, "afe.json");
  pneu_circuit c;
  pneu_circuit_init(&c, &p);
  pneu_circuit_initial(&c, y);
  c.m.body[0] = PNEU_BODY_SLIP_POS;
  mid_state(&c, y, 0.2, 0.9);
  const double us[] = {0.6, -0.45, 0.98, -0.98}; /* off the kinks at ±δ, ±1 */
  char label[64];
  for (size_t i = 0; i < sizeof us / sizeof us[0]; ++i) {
    y[c.L.u] = us[i];
    c.m.prop.dir = i % 2 ? -1 : 1;
    snprintf(label, sizeof label, "proportional R2 at u = %g", us[i]);
    check_jacobian(&c, y, label);
  }
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_flow_partials),
      cmocka_unit_test(test_flow_partials_shut),
      cmocka_unit_test(test_temperature_dp),
      cmocka_unit_test(test_program_level), cmocka_unit_test(test_valve_timing),
      cmocka_unit_test(test_program_end_stop_and_laminar),
      cmocka_unit_test(test_spring_brake),
      cmocka_unit_test(test_circuit_level),
      cmocka_unit_test(test_netlist_check_valves),
      cmocka_unit_test(test_proportional_valve),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
