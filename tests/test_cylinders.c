/*
 * A body's own cylinder (issue 23 items 1-2, issue 24's cylinders): a body carrying its own
 * parameters may carry its cylinder's bore D, rod diameter d (0: rodless), stroke L and dead
 * lengths x01, x02; its face a (+x) then has the area A_a = π D²/4 and its face b (-x, the rod
 * side) A_b = π (D² - d²)/4, its chambers' volumes W_a = A_a (x + x01), W_b = A_b (L - x + x02)
 * and its end stops 0 and L. Geometry it does not set is the drive's cylinder.* (the article's
 * instance keeps those names). Facts checked, on the article's drive (paper.json) with an
 * independent sub-drive added: body "sled" between chamber Q1 (side 1, fed from the supply
 * through an open restriction) and a closed chamber Q2 (side 2: a gas spring):
 *   - static force balance of a double-acting rod cylinder (D 32 mm, d 12 mm): at the end of
 *     the cycle the sled is at rest mid-stroke (|v| < 1 µm/s) with |p_Q1·A_a - p_Q2·A_b -
 *     F_ext| <= F_c + k_visc·|v| + 1e-6 N (its friction, F_c = 0.01 N, the only other force),
 *     p_Q1 within 1e-4 of the supply, while the rodless balance p_Q1·A_a - p_Q2·A_a - F_ext
 *     is off by more than 50 N (the rod matters);
 *   - the chambers follow the body against A·x: W_Q1 = A_a (x + x01), W_Q2 = A_b (L - x + x02)
 *     with the sled's own L, x01, x02 (not the drive's) within 1e-12 m³ at every row;
 *   - a second cylinder of another bore (sled2, D 20 mm, rodless) in the same netlist gets its
 *     own areas: the circuit's and its chambers' areas are π D²/4 of each (1e-15 relative), and
 *     its Jacobian row dv'/dp_b = -A_b/m (1e-12) matches central differences (1e-6);
 *   - the carriage (the article's instance, cylinder.*) keeps A = π·0.04²/4 and its cycle.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "circuit/circuit.h"
#include "circuit/jacobian.h"
#include "pneudrive/pneudrive.h"
#include "test_util.h"

static void set(pneu_params *p, const char *fmt, const char *name, double v, const char *unit) {
  char a[128];
  pneu_error err;
  snprintf(a, sizeof a, fmt, name, v, unit);
  if (pneu_params_set(p, a, &err) != PNEU_OK) fail_msg("%s: %s", a, err.message);
}

static const double MASS = 2.0, F_EXT = 20.0, F_STATIC = 0.01, K_VISC = 400.0;
static const double BORE = 0.032, ROD = 0.012, STROKE = 0.25, X01 = 0.005, X02 = 0.012;

/* Body NAME between chamber NAME_1 (side 1, fed from the supply) and NAME_2 (side 2, closed),
 * with its own cylinder (bore, rod, stroke, x01, x02; 0: the drive's). */
static void add_cylinder(pneu_params *p, const char *name, double bore, double rod,
                         double stroke, double x01, double x02) {
  char c1[24], c2[24];
  snprintf(c1, sizeof c1, "%s_1", name);
  snprintf(c2, sizeof c2, "%s_2", name);
  pneu_netlist_def *d = &p->netlist;
  test_cylinder_chambers(d, name);
  d->c[d->n++] = test_comp(name, "body", c1, c2, "carriage");
  set(p, "netlist.%s.mass=%g %s", name, MASS, "kg");
  set(p, "netlist.%s.F_ext=%g %s", name, F_EXT, "N");
  set(p, "netlist.%s.F_coulomb=%g %s", name, F_STATIC, "N");
  set(p, "netlist.%s.F_static=%g %s", name, F_STATIC, "N");
  set(p, "netlist.%s.k_visc=%g %s", name, K_VISC, "N.s/m");
  set(p, "netlist.%s.bore=%g %s", name, bore, "m");
  set(p, "netlist.%s.rod=%g %s", name, rod, "m");
  set(p, "netlist.%s.stroke=%g %s", name, stroke, "m");
  set(p, "netlist.%s.x01=%g %s", name, x01, "m");
  set(p, "netlist.%s.x02=%g %s", name, x02, "m");
}

static void drive(pneu_params *p, int second) {
  load_example(p, "paper.json");
  pneu_netlist_reference(p->control.level, &p->netlist);
  p->netlist.c[p->netlist.n++] = test_comp("carriage", "body", "P1", "P2", "carriage");
  p->netlist.c[p->netlist.n++] = test_comp("brake", "brake", "P5", "carriage", "brake");
  add_cylinder(p, "sled", BORE, ROD, STROKE, X01, X02);
  if (second) add_cylinder(p, "sled2", 0.020, 0.0, 0.0, 0.0, 0.0);
  pneu_error err;
  if (pneu_params_validate(p, &err) != PNEU_OK) fail_msg("%s", err.message);
}

static double area(double d) { return PNEU_PI * d * d / 4; }

static void rod_cylinder_balance(void **state) {
  (void)state;
  pneu_params p;
  drive(&p, 0);
  pneu_trace tr;
  pneu_result r;
  run_cycle(&p, &tr, &r);
  const double *last = pneu_trace_row(&tr, tr.rows - 1);
  const double x = last[test_col(&tr, "x_sled_m")], v = last[test_col(&tr, "v_sled_m_s")];
  const double pa = last[test_col(&tr, "psled_1_Pa")], pb = last[test_col(&tr, "psled_2_Pa")];
  const double Aa = area(BORE), Ab = area(BORE) - area(ROD);
  const double balance = pa * Aa - pb * Ab - F_EXT, rodless = pa * Aa - pb * Aa - F_EXT;
  print_message("rod cylinder at rest: x %.6f m, v %.2e m/s, p_A %.1f Pa, p_B %.1f Pa, "
                "p_A A_A - p_B A_B - F %.3e N (rodless balance %.1f N)\n",
                x, v, pa, pb, balance, rodless);
  assert_lt(fabs(v), 1e-6);                     /* at rest (creeping in at < 1 µm/s) ... */
  assert_lt(0.01, x);                           /* ... mid-stroke, off both stops */
  assert_lt(x, STROKE - 0.01);
  /* friction F_c + k_visc·v and nothing else holds it: within 1e-6 N of that */
  assert_true(fabs(balance) <= F_STATIC + K_VISC * fabs(v) + 1e-6);
  assert_rel(pa, p.gas.p_supply, 1e-4);
  assert_lt(50.0, fabs(rodless));
  pneu_trace_free(&tr);
}

static void chambers_follow_against_area(void **state) {
  (void)state;
  pneu_params p;
  drive(&p, 0);
  pneu_circuit *c = malloc(sizeof *c);
  assert_non_null(c);
  pneu_circuit_init(c, &p);
  const int na = pneu_net_find_node(&c->net, "sled_1"), nb = pneu_net_find_node(&c->net, "sled_2");
  assert_true(na >= 0 && nb >= 0);
  pneu_trace tr;
  pneu_result r;
  run_cycle(&p, &tr, &r);
  const double Aa = area(BORE), Ab = area(BORE) - area(ROD);
  double y[PNEU_MAX_STATES];
  pneu_circuit_initial(c, y);
  double worst = 0.0;
  for (size_t i = 0; i < tr.rows; ++i) {
    const double *row = pneu_trace_row(&tr, i);
    const double x = row[test_col(&tr, "x_sled_m")];
    y[c->body[1].ix] = x;
    double Wa, Wb, dW;
    pneu_net_volume(&c->net.node[na].ch, y, &Wa, &dW);
    pneu_net_volume(&c->net.node[nb].ch, y, &Wb, &dW);
    assert_close(Wa, Aa * (x + X01), 1e-12);
    assert_close(Wb, Ab * (STROKE - x + X02), 1e-12);
    worst = fmax(worst, fabs(Wb - Ab * (STROKE - x + X02)));
  }
  print_message("%zu rows, worst |W_b - A_b (L - x + x02)| %.2e m^3\n", tr.rows, worst);
  pneu_trace_free(&tr);
  free(c);
}

static void second_bore_own_areas(void **state) {
  (void)state;
  pneu_params p;
  drive(&p, 1);
  pneu_circuit *c = malloc(sizeof *c);
  double *J = malloc(sizeof(double) * PNEU_MAX_STATES * PNEU_MAX_STATES);
  assert_non_null(c);
  assert_non_null(J);
  pneu_circuit_init(c, &p);
  assert_int_equal(c->nbodies, 3);
  assert_rel(c->body[0].S, area(p.cylinder.bore), 1e-15); /* the carriage: cylinder.* */
  assert_rel(c->body[0].Sb, area(p.cylinder.bore), 1e-15);
  assert_rel(c->body[1].S, area(BORE), 1e-15);
  assert_rel(c->body[1].Sb, area(BORE) - area(ROD), 1e-15);
  assert_rel(c->body[2].S, area(0.020), 1e-15);
  assert_rel(c->body[2].Sb, area(0.020), 1e-15);
  assert_rel(c->body[2].stroke, p.cylinder.stroke, 0.0); /* 0: the drive's */
  const int n2 = pneu_net_find_node(&c->net, "sled2_2");
  assert_rel(c->net.node[n2].ch.area, area(0.020), 1e-15);
  assert_rel(c->net.node[pneu_net_find_node(&c->net, "sled_2")].ch.area,
             area(BORE) - area(ROD), 1e-15);
  double y[PNEU_MAX_STATES];
  pneu_circuit_initial(c, y);
  for (int k = 1; k < 3; ++k) { /* each body's row: dv'/dp = ±A/m */
    const pneu_cbody *b = &c->body[k];
    y[b->ix] = 0.1;
    y[b->iv] = 0.3;
    y[b->face_ip[0]] = 4e5;
    y[b->face_ip[1]] = 2e5;
    c->m.body[k] = PNEU_BODY_SLIP_POS;
    c->m.contact[k] = 0;
  }
  const int n = c->L.n;
  pneu_circuit_jacobian(c, 0.0, y, J);
  for (int k = 1; k < 3; ++k) {
    const pneu_cbody *b = &c->body[k];
    assert_rel(J[b->iv * n + b->face_ip[0]], b->S / MASS, 1e-12);
    assert_rel(J[b->iv * n + b->face_ip[1]], -b->Sb / MASS, 1e-12);
    for (int f = 0; f < 2; ++f) {
      const int j = b->face_ip[f];
      double yp[PNEU_MAX_STATES], ym[PNEU_MAX_STATES], fp[PNEU_MAX_STATES], fm[PNEU_MAX_STATES];
      memcpy(yp, y, sizeof yp);
      memcpy(ym, y, sizeof ym);
      const double h = 1e-6 * y[j];
      yp[j] += h;
      ym[j] -= h;
      pneu_circuit_rhs(c, 0.0, yp, fp);
      pneu_circuit_rhs(c, 0.0, ym, fm);
      assert_rel(J[b->iv * n + j], (fp[b->iv] - fm[b->iv]) / (2 * h), 1e-6);
    }
  }
  /* the carriage's cycle is the article's whatever the other cylinders are */
  pneu_params alone;
  load_example(&alone, "paper.json");
  pneu_trace ta, tb;
  pneu_result ra, rb;
  run_cycle(&alone, &ta, &ra);
  run_cycle(&p, &tb, &rb);
  print_message("carriage rest: alone %.9f m at %.6f s, with the cylinders %.9f m at %.6f s\n",
                ra.x_stop, ra.t_stop, rb.x_stop, rb.t_stop);
  assert_close(rb.x_stop, ra.x_stop, 1e-6);
  assert_close(rb.t_stop, ra.t_stop, 1e-4);
  pneu_trace_free(&ta);
  pneu_trace_free(&tb);
  free(J);
  free(c);
}

int main(void) {
  const struct CMUnitTest tests[] = {cmocka_unit_test(rod_cylinder_balance),
                                     cmocka_unit_test(chambers_follow_against_area),
                                     cmocka_unit_test(second_bore_own_areas)};
  return cmocka_run_group_tests(tests, NULL, NULL);
}
