/*
 * The relief valve (src/circuit/relief.c), any number of them, on tests/data/relief.json
 * (examples/paper_mufflers.json with rv1 on chamber 2: ISO 6358, C = 0.5 l/(s.bar), b = 0.3,
 * cracking at 1.5 bar; rv2 on chamber 1 cracking at 50 bar). Closed-form facts:
 *   - open, g = p_a - p_b - p_cr = 0.5 bar above cracking: G = u·C·ρ0·p_a·sqrt(T0/T_a)·ψ(r),
 *     u = g/(g + p_cr) = 1/4, ψ = sqrt(1 - ((r - b)/(1 - b))²), r = p_b/p_a (relative 1e-12);
 *   - cracking: shut 100 Pa below p_cr (G exactly 0), open 100 Pa above with the event
 *     "rv1: relief valve opened"; continuous at the switch (u = 0 at g = 0: 0.01 Pa above
 *     cracking the flow is below 1e-6 of the flow at 0.5 bar);
 *   - the analytic Jacobian of the open valve against central differences of the right-hand
 *     side (chamber 2's pressure row and column, relative 1e-6; the valve's part over 1 % of it);
 *   - the cycle: rv1 holds chamber 2's peak below the peak without relief valves (the same
 *     drive, paper_mufflers.json) and above p_a + p_cr (it opened); rv2 never opens (its flow
 *     column is 0 in every row), rv1's is positive in some.
 */
#include "pneudrive/pneudrive.h"
#include "test_util.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "circuit/circuit.h"
#include "circuit/jacobian.h"

static void load(pneu_circuit *c, pneu_params *p) {
  pneu_error err;
  char path[512];
  snprintf(path, sizeof path, "%s/tests/data/relief.json", PNEU_SOURCE_DIR);
  pneu_params_default(p);
  if (pneu_params_load_file(p, path, &err)) fail_msg("%s", err.message);
  if (c) pneu_circuit_init(c, p);
}

/* The state index of chamber name's pressure. */
static int ip(const pneu_circuit *c, const char *name) {
  const int i = pneu_net_find_node(&c->net, name);
  assert_true(i >= 0);
  return c->net.node[i].ch.ip;
}

static double edge_flow(const pneu_circuit *c, const double *y, int k, double *T) {
  pneu_eval e;
  pneu_circuit_eval(c, y, &e);
  if (T) *T = e.T[c->net.edge[k].a];
  return e.G[k];
}

static const double PCR = 1.5e5, C = 0.5e-8, B = 0.3;

static void closed_form(void **state) {
  (void)state;
  pneu_circuit c;
  pneu_params p;
  load(&c, &p);
  double y[PNEU_MAX_STATES];
  pneu_circuit_initial(&c, y);
  const int k = pneu_net_find_edge(&c.net, "rv1");
  assert_true(k >= 0);
  const double pa = p.gas.p_atm, g = 0.5e5, pu = pa + PCR + g;
  y[ip(&c, "P2")] = pu;
  c.m.edge[k] = 1;
  double T;
  const double G = edge_flow(&c, y, k, &T);
  const double u = g / (g + PCR), r = pa / pu, s = (r - B) / (1 - B);
  assert_rel(u, 0.25, 1e-15);
  assert_rel(G, u * C * 1.185 * pu * sqrt(293.15 / T) * sqrt(1 - s * s), 1e-12);
}

static void cracking(void **state) {
  (void)state;
  pneu_circuit c;
  pneu_params p;
  load(&c, &p);
  double y[PNEU_MAX_STATES];
  pneu_circuit_initial(&c, y);
  const int k = pneu_net_find_edge(&c.net, "rv1"), i2 = ip(&c, "P2");
  const double pa = p.gas.p_atm;
  pneu_event ev[PNEU_MAX_EVENTS_PER_STEP];
  y[i2] = pa + PCR - 100.0;
  c.m.edge[k] = 0;
  (void)pneu_circuit_settle(&c, 0.0, y, ev, 0);
  assert_int_equal(c.m.edge[k], 0);
  assert_true(edge_flow(&c, y, k, NULL) == 0.0);
  y[i2] = pa + PCR + 100.0;
  const int n = pneu_circuit_settle(&c, 0.0, y, ev, 0);
  assert_int_equal(c.m.edge[k], 1);
  int found = 0;
  for (int i = 0; i < n; ++i)
    found |= ev[i].kind == PNEU_EVENT_VALVE && strstr(ev[i].what, "rv1: relief valve opened");
  assert_true(found);
  y[i2] = pa + PCR + 0.01;
  const double G_crack = edge_flow(&c, y, k, NULL);
  y[i2] = pa + PCR + 0.5e5;
  const double G_open = edge_flow(&c, y, k, NULL);
  assert_true(G_crack > 0 && G_crack < 1e-6 * G_open);
}

static void jacobian(void **state) {
  (void)state;
  pneu_circuit c;
  pneu_params p;
  load(&c, &p);
  double y[PNEU_MAX_STATES], f1[PNEU_MAX_STATES], f2[PNEU_MAX_STATES];
  pneu_circuit_initial(&c, y);
  const int k = pneu_net_find_edge(&c.net, "rv1"), i2 = ip(&c, "P2"), n = c.L.n;
  y[i2] = p.gas.p_atm + PCR + 0.7e5;
  c.m.edge[k] = 1;
  double *J = calloc((size_t)n * (size_t)n, sizeof *J);
  assert_non_null(J);
  pneu_circuit_jacobian(&c, 0.0, y, J);
  const double h = 1.0; /* Pa */
  y[i2] += h;
  pneu_circuit_rhs(&c, 0.0, y, f1);
  y[i2] -= 2 * h;
  pneu_circuit_rhs(&c, 0.0, y, f2);
  y[i2] += h;
  const double fd = (f1[i2] - f2[i2]) / (2 * h);
  print_message("d p2' / d p2: analytic %.9g, central differences %.9g\n", J[i2 * n + i2], fd);
  assert_rel(J[i2 * n + i2], fd, 1e-6);
  /* and the valve's own part is in it: shut, the entry differs by more than 1 % */
  const double open = J[i2 * n + i2];
  c.m.edge[k] = 0;
  pneu_circuit_jacobian(&c, 0.0, y, J);
  print_message("shut: %.9g\n", J[i2 * n + i2]);
  assert_true(fabs(open - J[i2 * n + i2]) > 0.01 * fabs(open));
  free(J);
}

/* The largest value of column name over the trace. */
static double peak(const pneu_trace *tr, const char *name, double *low) {
  const int col = pneu_trace_column_find(tr, name);
  assert_true(col >= 0);
  double m = -INFINITY, l = INFINITY;
  for (size_t i = 0; i < tr->rows; ++i) {
    const double v = tr->data[i * pneu_trace_ncols(tr) + (size_t)col];
    m = fmax(m, v);
    l = fmin(l, v);
  }
  if (low) *low = l;
  return m;
}

static void cycle(void **state) {
  (void)state;
  pneu_params p, q;
  load(NULL, &p);
  load_example(&q, "paper_mufflers.json");
  pneu_trace a, b;
  pneu_result ra, rb;
  run_cycle(&p, &a, &ra);
  run_cycle(&q, &b, &rb);
  double lo2, lo1;
  const double with = peak(&a, "p2_Pa", NULL), without = peak(&b, "p2_Pa", NULL);
  const double g1 = peak(&a, "G_rv1_kg_s", &lo1), g2 = peak(&a, "G_rv2_kg_s", &lo2);
  print_message("peak p2 %.6g Pa with rv1 (cracking at %.6g Pa), %.6g Pa without; peak G rv1 "
                "%.4g kg/s\n", with, p.gas.p_atm + PCR, without, g1);
  assert_true(ra.stopped && rb.stopped);
  assert_true(with > p.gas.p_atm + PCR && with < without - 0.5e5);
  assert_true(g1 > 0 && lo1 >= 0);
  assert_true(g2 == 0 && lo2 == 0);
  pneu_trace_free(&a);
  pneu_trace_free(&b);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(closed_form),
      cmocka_unit_test(cracking),
      cmocka_unit_test(jacobian),
      cmocka_unit_test(cycle),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
