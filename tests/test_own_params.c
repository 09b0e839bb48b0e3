/*
 * A component instance carries its own parameters (issue 23, item 1, restriction-like types):
 * an inline "params": {...} in the netlist, in datasheet units, from its type's fragment
 * (src/circuit/restriction.c, checkvalve.c), and --set netlist.NAME.KEY=VALUE. Facts:
 *   - tests/data/inline_params.json (examples/paper_mufflers.json with its mufflers' parameters
 *     inline, ISO 6358, and a third muffler g3 that pneu_params has no field for): the values
 *     are read in their units (1.2 l/(s.bar) = 1.2e-8 m³/(s·Pa), relative 1e-12), and at one
 *     state each muffler's flow is the ISO 6358 closed form with its own C and b,
 *     G = C·ρ0·p_u·sqrt(T0/T_u)·sqrt(1 - ((r - b)/(1 - b))²), r = p_a/p_u (relative 1e-12),
 *     muffler2's C the closed form of its qn = 500 l/min at 6 -> 5 bar gauge; the two
 *     mufflers on one chamber (muffler1, g3) give different flows;
 *   - --set netlist.muffler1.d to its group's value gives the cycle of paper_mufflers.json bit
 *     for bit (the instance copies its group, only d is set); another value changes it;
 *   - the file written back (pneu_params_write_json) loads to the same own parameters;
 *   - named groups of the file (tests/data/groups.json: "groups": {"exhaust": ..., "meter": ...}
 *     shared by both mufflers and both check throttles of paper_mufflers.json, muffler2 setting
 *     its own xi on top): each instance holds the group's values (its own where it sets one,
 *     the fragment's defaults elsewhere), and the cycle is bit for bit the one of
 *     paper_mufflers.json with the same values set on its groups valve.muffler1/2, dr1/2;
 *     --set netlist.muffler1.xi changes muffler1 alone, not the other user of its group;
 *   - an old file's groups valve.muffler1, valve.dr2 (tests/data/old_groups.json; no fields of
 *     pneu_params any more) land on the components that use them: the cycle is bit for bit
 *     paper_mufflers.json's with the same values set on those components, and --set
 *     valve.muffler1.xi reaches muffler1.
 */
#include "pneudrive/pneudrive.h"
#include "test_util.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "circuit/circuit.h"


static const pneu_component_def *comp(const pneu_params *p, const char *name) {
  for (int i = 0; i < p->netlist.n; ++i)
    if (strcmp(p->netlist.c[i].name, name) == 0) return &p->netlist.c[i];
  fail_msg("no component %s", name);
  return NULL;
}

/* ISO 6358, subsonic or choked, at full opening. */
static double iso_flow(double C, double b, double pu, double Tu, double pd) {
  const double r = pd / pu, s = r > b ? (r - b) / (1 - b) : 0;
  return C * 1.185 * pu * sqrt(293.15 / Tu) * sqrt(1 - s * s);
}

static void two_instances(void **state) {
  (void)state;
  pneu_params p;
  load_test_data(&p, "inline_params.json");
  const pneu_component_def *m1 = comp(&p, "muffler1"), *m2 = comp(&p, "muffler2"),
                           *g3 = comp(&p, "g3");
  assert_true(m1->own && m2->own && g3->own);
  assert_int_equal(m1->own_params.restriction.law, PNEU_FLOW_ISO6358);
  assert_rel(m1->own_params.restriction.C, 1.2e-8, 1e-12);
  assert_rel(g3->own_params.restriction.C, 0.4e-8, 1e-12);
  assert_rel(g3->own_params.restriction.b, 0.2, 1e-15);
  assert_rel(m2->own_params.restriction.qn, 0.5 / 60, 1e-12);
  /* the unset keys take the fragment's defaults (a muffler: d 8 mm, xi 20) */
  assert_rel(g3->own_params.restriction.d, 0.008, 1e-15);
  assert_rel(g3->own_params.restriction.xi, 20, 1e-15);
  pneu_circuit c;
  pneu_circuit_init(&c, &p);
  double y[PNEU_MAX_STATES];
  pneu_circuit_initial(&c, y);
  const int e2 = pneu_net_find_node(&c.net, "E2"), e5 = pneu_net_find_node(&c.net, "E5");
  assert_true(e2 >= 0 && e5 >= 0);
  y[c.net.node[e2].ch.ip] = 3e5;
  y[c.net.node[e5].ch.ip] = 2.5e5;
  pneu_eval e;
  pneu_circuit_eval(&c, y, &e);
  const double pa = p.gas.p_atm;
  const int k1 = pneu_net_find_edge(&c.net, "muffler1"), k2 = pneu_net_find_edge(&c.net, "muffler2"),
            k3 = pneu_net_find_edge(&c.net, "g3");
  assert_true(k1 >= 0 && k2 >= 0 && k3 >= 0);
  assert_rel(e.G[k1], iso_flow(1.2e-8, 0.3, 3e5, e.T[e2], pa), 1e-12);
  assert_rel(e.G[k3], iso_flow(0.4e-8, 0.2, 3e5, e.T[e2], pa), 1e-12);
  /* muffler2's C from its qn: q_nN = C·p1·sqrt(1 - ((p2/p1 - b)/(1 - b))²), 7.01325 -> 6.01325 bar */
  const double s = (6.01325 / 7.01325 - 0.3) / 0.7, C2 = (0.5 / 60) / (7.01325e5 * sqrt(1 - s * s));
  assert_rel(e.G[k2], iso_flow(C2, 0.3, 2.5e5, e.T[e5], pa), 1e-12);
  assert_true(e.G[k1] > 2 * e.G[k3]); /* two mufflers on E2, different flows */
}

static void set_reaches_instance(void **state) {
  (void)state;
  pneu_params p, q, w;
  load_example(&p, "paper_mufflers.json");
  q = p;
  w = p;
  pneu_error err;
  assert_int_equal(pneu_params_set(&q, "netlist.muffler1.d=8 mm", &err), PNEU_OK);
  assert_true(comp(&q, "muffler1")->own);
  assert_int_equal(pneu_params_validate(&q, &err), PNEU_OK);
  assert_int_equal(pneu_params_set(&w, "netlist.muffler1.params.d=2 mm", &err), PNEU_OK);
  assert_rel(comp(&w, "muffler1")->own_params.restriction.d, 0.002, 1e-15);
  pneu_trace a, b, x;
  pneu_result ra, rb, rx;
  run_cycle(&p, &a, &ra);
  run_cycle(&q, &b, &rb);
  run_cycle(&w, &x, &rx);
  assert_int_equal(a.rows, b.rows);
  for (size_t k = 0; k < a.rows * pneu_trace_ncols(&a); ++k) assert_true(a.data[k] == b.data[k]);
  assert_true(ra.stopped && rb.stopped);
  /* a muffler of a quarter of the area throttles chamber 2's exhaust: the stop comes later */
  assert_true(!rx.stopped || rx.t_stop > ra.t_stop + 0.01);
  pneu_trace_free(&a);
  pneu_trace_free(&b);
  pneu_trace_free(&x);
}

static void written_back(void **state) {
  (void)state;
  pneu_params p, q;
  load_test_data(&p, "inline_params.json");
  FILE *f = tmpfile();
  assert_non_null(f);
  pneu_error err;
  assert_int_equal(pneu_params_write_json(&p, f, &err), PNEU_OK);
  static char text[1 << 16];
  rewind(f);
  const size_t len = fread(text, 1, sizeof text, f);
  assert_true(len > 0 && len < sizeof text);
  assert_int_equal(fclose(f), 0);
  pneu_params_default(&q);
  if (pneu_params_load_string(&q, text, len, "written.json", &err)) fail_msg("%s", err.message);
  for (int i = 0; i < p.netlist.n; ++i) {
    assert_int_equal(p.netlist.c[i].own, q.netlist.c[i].own);
    if (p.netlist.c[i].own)
      assert_memory_equal(&p.netlist.c[i].own_params.restriction,
                          &q.netlist.c[i].own_params.restriction, sizeof(pneu_restriction));
  }
}

static void set_ok(pneu_params *p, const char *assignment) {
  pneu_error err;
  if (pneu_params_set(p, assignment, &err) != PNEU_OK) fail_msg("%s", err.message);
}

static void named_groups(void **state) {
  (void)state;
  pneu_params g, old;
  load_test_data(&g, "groups.json");
  const pneu_component_def *m1 = comp(&g, "muffler1"), *m2 = comp(&g, "muffler2"),
                           *d1 = comp(&g, "dr1"), *d2 = comp(&g, "dr2");
  assert_true(m1->own && m2->own && d1->own && d2->own);
  assert_rel(m1->own_params.restriction.d, 0.006, 1e-15);
  assert_rel(m1->own_params.restriction.xi, 25, 1e-15);
  assert_rel(m2->own_params.restriction.d, 0.006, 1e-15); /* the group's */
  assert_rel(m2->own_params.restriction.xi, 30, 1e-15);   /* its own on top */
  assert_rel(d1->own_params.check_throttle.throttle.d, 5e-4, 1e-15);
  assert_rel(d2->own_params.check_throttle.p_crack, 3e4, 1e-12);
  assert_rel(d2->own_params.check_throttle.check.d, 0.004, 1e-15); /* the fragment's default */
  /* the same values on the old groups of paper_mufflers.json */
  load_example(&old, "paper_mufflers.json");
  static const char *const sets[] = {
      "valve.muffler1.d=6mm", "valve.muffler1.xi=25", "valve.muffler2.d=6mm",
      "valve.muffler2.xi=30", "valve.dr1.throttle.d=0.5mm", "valve.dr1.throttle.xi=90",
      "valve.dr1.p_crack=0.3bar", "valve.dr2.throttle.d=0.5mm", "valve.dr2.throttle.xi=90",
      "valve.dr2.p_crack=0.3bar"};
  for (size_t k = 0; k < sizeof sets / sizeof sets[0]; ++k) set_ok(&old, sets[k]);
  pneu_trace a, b;
  pneu_result ra, rb;
  run_cycle(&old, &a, &ra);
  run_cycle(&g, &b, &rb);
  assert_true(ra.stopped && rb.stopped);
  assert_int_equal(a.rows, b.rows);
  assert_memory_equal(a.data, b.data, a.rows * (size_t)pneu_trace_ncols(&a) * sizeof(double));
  pneu_trace_free(&a);
  pneu_trace_free(&b);
  /* each user of a group keeps its own copy */
  set_ok(&g, "netlist.muffler1.xi=40");
  assert_rel(comp(&g, "muffler1")->own_params.restriction.xi, 40, 1e-15);
  assert_rel(comp(&g, "muffler2")->own_params.restriction.xi, 30, 1e-15);
}

static void old_groups(void **state) {
  (void)state;
  pneu_params o, n;
  load_test_data(&o, "old_groups.json");
  assert_true(comp(&o, "muffler1")->own && comp(&o, "dr2")->own);
  assert_rel(comp(&o, "muffler1")->own_params.restriction.d, 0.006, 1e-15);
  assert_rel(comp(&o, "dr2")->own_params.check_throttle.throttle.d, 5e-4, 1e-15);
  assert_rel(comp(&o, "dr2")->own_params.check_throttle.check.d, 0.004, 1e-15); /* default */
  load_example(&n, "paper_mufflers.json");
  set_ok(&n, "netlist.muffler1.d=6mm");
  set_ok(&n, "netlist.muffler1.xi=25");
  set_ok(&n, "netlist.dr2.throttle.d=0.5mm");
  set_ok(&n, "netlist.dr2.p_crack=0.3bar");
  pneu_trace a, b;
  pneu_result ra, rb;
  run_cycle(&o, &a, &ra);
  run_cycle(&n, &b, &rb);
  assert_int_equal(a.rows, b.rows);
  assert_memory_equal(a.data, b.data, a.rows * (size_t)pneu_trace_ncols(&a) * sizeof(double));
  pneu_trace_free(&a);
  pneu_trace_free(&b);
  set_ok(&o, "valve.muffler1.xi=40");
  assert_rel(comp(&o, "muffler1")->own_params.restriction.xi, 40, 1e-15);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(two_instances),
      cmocka_unit_test(set_reaches_instance),
      cmocka_unit_test(written_back),
      cmocka_unit_test(named_groups),
      cmocka_unit_test(old_groups),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
