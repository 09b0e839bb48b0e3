/*
 * The proportional 5/3 distributor Р2 (src/circuit/propvalve.c) in examples/afe.json.
 * Closed-form facts:
 *   - symmetry u <-> -u: at mirrored chamber pressures (p1 <-> p2) the flow into chamber 1 at u
 *     equals the flow into chamber 2 at -u, port by port (relative 1e-12; the same restriction
 *     laws at the same pressures);
 *   - the dead band: for |u| <= deadband every port is shut, the flows exactly 0; just outside
 *     it the opening is (|u| - δ)/(1 - δ) (relative 1e-12);
 *   - the stepper: a command is rounded to whole steps (stroke/step per unit of u) and the
 *     spool's ramp of |Δu| takes |Δu|/r, r = step_rate·step/stroke: the first ramp 0 -> +1 ends
 *     at 1/r, the switch F (at a time) to -1 ends 2/r later (located events, 1e-9 s);
 *   - the afe cycle runs to the stop: F at the switch, the brake once v = 0;
 *   - control.t_brake: the brake D is commanded at t_brake when the carriage still moves (the
 *     located event at t_brake within 1e-9 s, v > 0 there); with F at 200 mm the carriage,
 *     braked while it runs, rests short of where it rests with the brake at v = 0; with F at the
 *     optimum (341.6 mm) the brake at v = 0 lets the trapped counter-pressure push the carriage
 *     back (v below -0.1 m/s after D) and the brake while running does not (v >= -0.01 m/s).
 */
#include "pneudrive/pneudrive.h"
#include "test_util.h"

#include <string.h>

#include "circuit/circuit.h"

static void load(pneu_circuit *c, pneu_params *p) {
  load_example(p, "afe.json");
  pneu_circuit_init(c, p);
}

static int edge(const pneu_circuit *c, const char *name) {
  const int k = pneu_net_find_edge(&c->net, name);
  assert_true(k >= 0);
  return k;
}

static void flows(const pneu_circuit *c, const double *y, double G[4]) {
  pneu_eval e;
  pneu_circuit_eval(c, y, &e);
  G[0] = e.G[edge(c, "prop_PA")];
  G[1] = e.G[edge(c, "prop_BT")];
  G[2] = e.G[edge(c, "prop_PB")];
  G[3] = e.G[edge(c, "prop_AT")];
}

static void symmetry(void **state) {
  (void)state;
  pneu_circuit c;
  pneu_params p;
  load(&c, &p);
  double y[PNEU_MAX_STATES], G[4], H[4];
  pneu_circuit_initial(&c, y);
  y[c.L.x] = 0.2;
  const double us[] = {0.06, 0.3, 0.77, 1.0};
  for (size_t i = 0; i < sizeof us / sizeof us[0]; ++i) {
    y[c.role_ip[PNEU_ROLE_SIDE1]] = 2.5e5;
    y[c.role_ip[PNEU_ROLE_SIDE2]] = 1.7e5;
    y[c.L.u] = us[i];
    flows(&c, y, G);
    y[c.role_ip[PNEU_ROLE_SIDE1]] = 1.7e5;
    y[c.role_ip[PNEU_ROLE_SIDE2]] = 2.5e5;
    y[c.L.u] = -us[i];
    flows(&c, y, H);
    assert_true(G[0] > 0 && G[1] > 0);     /* u > 0: P -> A fills 1, B -> T drains 2 */
    assert_true(G[2] == 0 && G[3] == 0);   /* and the other ports are shut */
    assert_rel(G[0], H[2], 1e-12);         /* P -> A at u  ==  P -> B at -u */
    assert_rel(G[1], H[3], 1e-12);         /* B -> T at u  ==  A -> T at -u */
    assert_true(H[0] == 0 && H[1] == 0);
  }
}

static void dead_band(void **state) {
  (void)state;
  pneu_circuit c;
  pneu_params p;
  load(&c, &p);
  const double d = p.control.prop.deadband;
  assert_true(d > 0);
  double y[PNEU_MAX_STATES], G[4];
  pneu_circuit_initial(&c, y);
  y[c.role_ip[PNEU_ROLE_SIDE1]] = 2.5e5;
  y[c.role_ip[PNEU_ROLE_SIDE2]] = 1.7e5;
  const double inside[] = {0.0, 0.5 * d, d, -0.5 * d, -d};
  for (size_t i = 0; i < sizeof inside / sizeof inside[0]; ++i) {
    y[c.L.u] = inside[i];
    flows(&c, y, G);
    for (int k = 0; k < 4; ++k) assert_true(G[k] == 0.0);
  }
  /* just outside: the opening (|u| - δ)/(1 - δ) of both active ports */
  const double u = d + 0.01;
  y[c.L.u] = u;
  pneu_eval e;
  pneu_circuit_eval(&c, y, &e);
  assert_rel(e.o[edge(&c, "prop_PA")].u, 0.01 / (1 - d), 1e-12);
  assert_rel(e.o[edge(&c, "prop_BT")].u, 0.01 / (1 - d), 1e-12);
  assert_true(e.o[edge(&c, "prop_PB")].u == 0.0);
}

static double event_time(const pneu_trace *tr, const char *what, int nth) {
  for (size_t i = 0; i < tr->nevents; ++i)
    if (strstr(tr->events[i].what, what) && nth-- == 0) return tr->events[i].t;
  return NAN;
}

static void ramp_time(void **state) {
  (void)state;
  pneu_params p;
  load_example(&p, "afe.json");
  p.control.switch_kind = PNEU_SWITCH_TIME;
  p.control.t_switch = 0.2;
  const double r = p.control.prop.step_rate * p.control.prop.step / p.control.prop.stroke;
  pneu_trace tr;
  pneu_result res;
  run_cycle(&p, &tr, &res);
  assert_close(event_time(&tr, "spool at u = 1", 0), 1.0 / r, 1e-9);
  assert_close(event_time(&tr, "F: switch", 0), 0.2, 1e-9);
  assert_close(event_time(&tr, "spool at u = -1", 0), 0.2 + 2.0 / r, 1e-9);
  const double tD = event_time(&tr, "D: v = 0", 0);
  assert_true(tD > 0.2);
  assert_close(event_time(&tr, "spool at u = 0", 0), tD + 1.0 / r, 1e-9);
  assert_true(res.stopped);
  pneu_trace_free(&tr);
}

static void quantize(void **state) {
  (void)state;
  pneu_prop_params pp = {.deadband = 0.05, .stroke = 2e-3, .step = 2e-5, .step_rate = 5000};
  /* 100 steps from centre to full opening: commands land on multiples of 0.01 */
  assert_close(pneu_prop_quantize(&pp, 0.123), 0.12, 1e-15);
  assert_close(pneu_prop_quantize(&pp, -0.126), -0.13, 1e-15);
  assert_true(pneu_prop_quantize(&pp, 1.7) == 1.0);
  assert_true(pneu_prop_quantize(&pp, -1.0) == -1.0);
  assert_close(pneu_prop_rate(&pp), 50.0, 1e-12);
}

static void afe_cycle(void **state) {
  (void)state;
  pneu_params p;
  load_example(&p, "afe.json");
  pneu_trace tr;
  pneu_result res;
  run_cycle(&p, &tr, &res);
  assert_true(res.stopped);
  assert_close(event_time(&tr, "F: switch", 0), res.t_cmd[1], 1e-12);
  /* F at x_switch (located: 1 µm) */
  for (size_t i = 0; i < tr.nevents; ++i)
    if (strstr(tr.events[i].what, "F: switch")) assert_close(tr.events[i].x, p.control.x_switch, 1e-6);
  pneu_trace_free(&tr);
}

/* profile [[0, 1], [0.2, -1]] is the afe command with F at t = 0.2 s: the same cycle */
static void profile_is_afe(void **state) {
  (void)state;
  pneu_params a, b;
  load_example(&a, "afe.json");
  a.control.switch_kind = PNEU_SWITCH_TIME;
  a.control.t_switch = 0.2;
  b = a;
  b.control.strategy = PNEU_STRATEGY_PROFILE;
  b.control.profile = (pneu_table){.n = 2, .x = {0.0, 0.2}, .y = {1.0, -1.0}};
  pneu_trace ta, tb;
  pneu_result ra, rb;
  run_cycle(&a, &ta, &ra);
  run_cycle(&b, &tb, &rb);
  assert_true(ra.stopped && rb.stopped);
  assert_close(ra.t_stop, rb.t_stop, 1e-9);
  assert_close(ra.x_stop, rb.x_stop, 1e-9);
  pneu_trace_free(&ta);
  pneu_trace_free(&tb);
}

/* The lowest speed after the brake command D. */
static double v_min_after_d(const pneu_trace *tr, double tD) {
  double v = INFINITY;
  for (size_t i = 0; i < tr->rows; ++i) {
    const double *row = pneu_trace_row(tr, i);
    if (row[PNEU_COL_TIME] >= tD) v = fmin(v, row[PNEU_COL_V]);
  }
  return v;
}

static void rebound(void **state) {
  (void)state;
  pneu_params p;
  load_example(&p, "afe.json");
  p.control.x_switch = 0.3416;
  pneu_trace tr;
  pneu_result r0, r1;
  run_cycle(&p, &tr, &r0);
  const double v0 = v_min_after_d(&tr, r0.t_cmd[3]);
  pneu_trace_free(&tr);
  p.control.t_brake = 0.5 * (r0.t_cmd[1] + r0.t_cmd[3]);
  run_cycle(&p, &tr, &r1);
  const double v1 = v_min_after_d(&tr, r1.t_cmd[3]);
  pneu_trace_free(&tr);
  print_message("F at 341.6 mm: D at v = 0: lowest v after D %.3f m/s, rest %.2f mm; D at %.4f "
                "s: lowest v %.4f m/s, rest %.2f mm\n", v0, 1e3 * r0.x_stop, r1.t_cmd[3], v1,
                1e3 * r1.x_stop);
  assert_true(r0.stopped && r1.stopped);
  assert_lt(v0, -0.1);
  assert_true(v1 >= -0.01);
}

static void brake_time(void **state) {
  (void)state;
  pneu_params p;
  load_example(&p, "afe.json");
  p.control.x_switch = 0.2;
  pneu_trace tr;
  pneu_result r0, r1;
  run_cycle(&p, &tr, &r0);
  pneu_trace_free(&tr);
  const double tF = r0.t_cmd[1], tD = r0.t_cmd[3]; /* F, and D at v = 0 */
  assert_lt(tF, tD);
  p.control.t_brake = 0.5 * (tF + tD);
  run_cycle(&p, &tr, &r1);
  assert_true(r1.stopped);
  assert_close(r1.t_cmd[3], p.control.t_brake, 1e-9);
  double vD = NAN;
  for (size_t i = 0; i < tr.nevents; ++i)
    if (strstr(tr.events[i].what, "D: t = t_brake")) vD = tr.events[i].v;
  print_message("D at v = 0: %.4f s, x_stop %.2f mm; D at t_brake %.4f s (v %.3f m/s): x_stop "
                "%.2f mm\n", tD, 1e3 * r0.x_stop, r1.t_cmd[3], vD, 1e3 * r1.x_stop);
  assert_true(vD > 0);
  assert_lt(r1.x_stop, r0.x_stop);
  pneu_trace_free(&tr);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(symmetry), cmocka_unit_test(dead_band), cmocka_unit_test(ramp_time),
      cmocka_unit_test(quantize), cmocka_unit_test(afe_cycle), cmocka_unit_test(profile_is_afe),
      cmocka_unit_test(brake_time), cmocka_unit_test(rebound),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
