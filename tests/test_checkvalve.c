/*
 * The throttle with check valve (ДР1/ДР2, src/circuit/checkvalve.c) and the mufflers Г1-Г4 as
 * netlist components, in examples/paper_mufflers.json. Closed-form facts:
 *   - direction asymmetry: at mirrored port pressures (same temperatures) the reverse flow over
 *     the forward flow is 1 + u_c·(d_c/d_t)²·sqrt(ξ_t/ξ_c), u_c = g/(g + p_cr), for the
 *     quadratic law of both parts (relative 1e-12);
 *   - cracking threshold: the check valve's mode follows p_b - p_a - p_cr: closed 100 Pa below
 *     the cracking pressure, open 100 Pa above, with an event; the flow is continuous across
 *     the switch (u_c = 0 at cracking; relative 1e-3 for a 0.02 Pa step; the slope there is finite, p_cr·dG_c/du_c / (p_cr)²);
 *   - mass conservation across the network: the chambers' net inflows sum to what the
 *     reservoirs exchange (each edge adds -G at a and +G at b; relative 1e-12);
 *   - the cycle with the mufflers and check valves runs to the stop, ДР1's check valve opens
 *     (filling chamber 1 goes through it) and ДР2's never does (chamber 2 only exhausts).
 */
#include "pneudrive/pneudrive.h"
#include "test_util.h"

#include <string.h>

#include "circuit/circuit.h"


/* The own parameters of component name of p's netlist (the old groups valve.dr1, valve.muffler1
 * ... are the instances' own since they are no fields of pneu_params). */
static const pneu_own_params *own(const pneu_params *p, const char *name) {
  for (int i = 0; i < p->netlist.n; ++i)
    if (strcmp(p->netlist.c[i].name, name) == 0) {
      assert_true(p->netlist.c[i].own);
      return &p->netlist.c[i].own_params;
    }
  fail_msg("no component %s", name);
  return NULL;
}
static void load(pneu_circuit *c, pneu_params *p) {
  load_example(p, "paper_mufflers.json");
  pneu_circuit_init(c, p);
}

static int node(const pneu_circuit *c, const char *name) {
  const int i = pneu_net_find_node(&c->net, name);
  assert_true(i >= 0);
  return i;
}

/* A state with every chamber at 2 bar, the carriage mid-stroke. */
static void base_state(pneu_circuit *c, double *y) {
  pneu_circuit_initial(c, y);
  for (int i = 0; i < c->net.nnodes; ++i)
    if (c->net.node[i].kind == PNEU_NODE_CHAMBER) y[c->net.node[i].ch.ip] = 2e5;
  y[c->L.x] = 0.2;
}

static double edge_flow(const pneu_circuit *c, const double *y, int k) {
  pneu_eval e;
  pneu_circuit_eval(c, y, &e);
  return e.G[k];
}

static void asymmetry(void **state) {
  (void)state;
  pneu_circuit c;
  pneu_params p;
  load(&c, &p);
  double y[PNEU_MAX_STATES];
  base_state(&c, y);
  const int k = pneu_net_find_edge(&c.net, "dr1");
  assert_true(k >= 0);
  const int ia = c.net.node[node(&c, "P1")].ch.ip, ib = c.net.node[node(&c, "S1")].ch.ip;
  /* forward a -> b: metered, the check valve closed */
  y[ia] = 3e5;
  y[ib] = 2e5;
  c.m.edge[k] = 0;
  const double Gf = edge_flow(&c, y, k);
  /* reverse, mirrored pressures, the check valve open */
  y[ia] = 2e5;
  y[ib] = 3e5;
  c.m.edge[k] = 1;
  const double Gr = edge_flow(&c, y, k);
  const pneu_check_throttle *ct = &own(&p, "dr1")->check_throttle; /* its own (old group) */
  const double g = 1e5 - ct->p_crack, uc = g / (g + ct->p_crack);
  const double dr = ct->check.d / ct->throttle.d;
  const double expect = 1.0 + uc * dr * dr * sqrt(ct->throttle.xi / ct->check.xi);
  assert_true(Gf > 0 && Gr < 0);
  assert_rel(-Gr / Gf, expect, 1e-12);
  assert_true(expect > 100); /* nearly free the other way */
}

static void cracking(void **state) {
  (void)state;
  pneu_circuit c;
  pneu_params p;
  load(&c, &p);
  double y[PNEU_MAX_STATES];
  const int k = pneu_net_find_edge(&c.net, "dr2");
  const int ia = c.net.node[node(&c, "P2")].ch.ip, ib = c.net.node[node(&c, "E2")].ch.ip;
  const double pcr = own(&p, "dr2")->check_throttle.p_crack;
  pneu_event ev[PNEU_MAX_EVENTS_PER_STEP];
  base_state(&c, y);
  y[ia] = 1.5e5;
  y[ib] = 1.5e5 + pcr - 100.0;
  c.m.edge[k] = 0;
  (void)pneu_circuit_settle(&c, 0.0, y, ev, 0);
  assert_int_equal(c.m.edge[k], 0);
  const double G_below = edge_flow(&c, y, k);
  y[ib] = 1.5e5 + pcr + 100.0;
  const int n = pneu_circuit_settle(&c, 0.0, y, ev, 0);
  assert_int_equal(c.m.edge[k], 1);
  int found = 0;
  for (int i = 0; i < n; ++i)
    if (ev[i].kind == PNEU_EVENT_VALVE && strstr(ev[i].what, "dr2: check valve opened")) found = 1;
  assert_true(found);
  /* continuity at the switch: 0.01 Pa either side of cracking */
  y[ib] = 1.5e5 + pcr + 0.01;
  const double G_above = edge_flow(&c, y, k);
  y[ib] = 1.5e5 + pcr - 0.01;
  c.m.edge[k] = 0;
  const double G_closed = edge_flow(&c, y, k);
  assert_rel(G_above, G_closed, 1e-3);
  assert_true(G_below < 0 && G_above < 0); /* b -> a: towards chamber 2 */
}

static void conservation(void **state) {
  (void)state;
  pneu_circuit c;
  pneu_params p;
  load(&c, &p);
  double y[PNEU_MAX_STATES];
  base_state(&c, y);
  const double pr[] = {4.1e5, 1.7e5, 2.3e5, 1.2e5, 3.3e5, 5.1e5, 1.3e5, 1.1e5};
  int j = 0;
  for (int i = 0; i < c.net.nnodes; ++i)
    if (c.net.node[i].kind == PNEU_NODE_CHAMBER) y[c.net.node[i].ch.ip] = pr[j++ % 8];
  for (int k = 0; k < c.net.nedges; ++k) c.m.edge[k] = 1;
  pneu_eval e;
  pneu_circuit_eval(&c, y, &e);
  double chambers = 0, reservoirs = 0, scale = 0;
  for (int i = 0; i < c.net.nnodes; ++i)
    if (c.net.node[i].kind == PNEU_NODE_CHAMBER) chambers += e.net[i];
  for (int k = 0; k < c.net.nedges; ++k) {
    const pneu_edge *ed = &c.net.edge[k];
    scale = fmax(scale, fabs(e.G[k]));
    if (c.net.node[ed->a].kind == PNEU_NODE_RESERVOIR) reservoirs += e.G[k];
    if (c.net.node[ed->b].kind == PNEU_NODE_RESERVOIR) reservoirs -= e.G[k];
  }
  assert_true(scale > 0);
  assert_close(chambers, reservoirs, 1e-12 * scale);
}

/* A datasheet nominal flow qn sets the ISO 6358 conductance of every flow law of every edge,
 * whatever its type or group: the muffler Г1 and both parts of ДР1 (before, only twelve named
 * restrictions had it: the muffler's qn changed nothing). At fixed port pressures the ISO flow
 * is proportional to C, so the flows of two qn are in the ratio of their conductances. */
static double muffler_flow(double qn, double *C, double *C_check) {
  pneu_params p;
  load_example(&p, "paper_mufflers.json");
  pneu_error err;
  char set[96];
  assert_int_equal(pneu_params_set(&p, "valve.muffler1.law=iso6358", &err), PNEU_OK);
  snprintf(set, sizeof set, "valve.muffler1.qn=%.17g", qn);
  assert_int_equal(pneu_params_set(&p, set, &err), PNEU_OK);
  snprintf(set, sizeof set, "valve.dr1.check.qn=%.17g", 2 * qn);
  assert_int_equal(pneu_params_set(&p, set, &err), PNEU_OK);
  static pneu_circuit c;
  pneu_circuit_init(&c, &p);
  const int k = pneu_net_find_edge(&c.net, "muffler1"), d = pneu_net_find_edge(&c.net, "dr1");
  assert_true(k >= 0 && d >= 0);
  *C = pneu_net_restriction(&c.p, &c.net.edge[k])->C;
  *C_check = ((const pneu_check_throttle *)(const void *)pneu_net_restriction(&c.p, &c.net.edge[d]))
                 ->check.C;
  assert_rel(*C, pneu_iso_conductance(qn, own(&p, "muffler1")->restriction.b), 1e-15);
  assert_rel(*C_check, pneu_iso_conductance(2 * qn, own(&p, "dr1")->check_throttle.check.b),
             1e-15);
  double y[PNEU_MAX_STATES];
  base_state(&c, y);
  y[c.net.node[c.net.edge[k].a].ch.ip] = 3e5; /* E2 at 3 bar into the atmosphere */
  return edge_flow(&c, y, k);
}

static void nominal_flows(void **state) {
  (void)state;
  double C1, C2, Cc1, Cc2;
  const double G1 = muffler_flow(5e-4, &C1, &Cc1), G2 = muffler_flow(1e-5, &C2, &Cc2);
  assert_true(G1 > 0 && G2 > 0);
  assert_rel(C1 / C2, 50.0, 1e-12); /* C is proportional to qn at one b */
  assert_rel(G1 / G2, C1 / C2, 1e-12);
  assert_rel(Cc1 / Cc2, 50.0, 1e-12);
}

static void cycle(void **state) {
  (void)state;
  pneu_params p;
  load_example(&p, "paper_mufflers.json");
  pneu_trace tr;
  pneu_result r;
  run_cycle(&p, &tr, &r);
  assert_true(r.stopped);
  int dr1 = 0, dr2 = 0;
  for (size_t i = 0; i < tr.nevents; ++i) {
    if (strstr(tr.events[i].what, "dr1: check valve opened")) dr1 = 1;
    if (strstr(tr.events[i].what, "dr2: check valve")) dr2 = 1;
  }
  assert_true(dr1);
  assert_false(dr2);
  pneu_trace_free(&tr);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(asymmetry),
      cmocka_unit_test(cracking),
      cmocka_unit_test(conservation),
      cmocka_unit_test(nominal_flows),
      cmocka_unit_test(cycle),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
