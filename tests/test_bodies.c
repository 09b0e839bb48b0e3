/*
 * Any number of bodies (issue 23 item 1, toward issue 24's cylinders): a netlist may hold up to
 * four components of type "body"; the first is the carriage (states x, v, columns x_m, v_m_s),
 * each further one has its own states x_NAME, v_NAME, columns x_NAME_m, v_NAME_m_s, its own
 * stick/slip and end-stop indicators, its faces on the chambers its ports a, b name, and the
 * chambers of volume "NAME.side1", "NAME.side2" follow its position (W = S (x + x01),
 * S (L - x + x02), the cylinder.* geometry). Facts checked, on the article's drive (paper.json)
 * with a second, independent sub-drive added: a frictionless body "sled" whose chamber Q1 is
 * fed from the supply and whose chamber Q2 is vented, both through open restrictions:
 *   - static force balance: at the end of the cycle the sled rests on its high end stop with
 *     S (p_Q1 - p_Q2) - F_ext = k_stop (x - L) within 1e-4 of S (p_Q1 - p_Q2), p_Q1 within
 *     1e-3 of the supply and p_Q2 within 1e-3 of the atmosphere; joined the other way round
 *     (a = Q2, b = Q1) it rests on its low stop, S (p_Q1 - p_Q2) + F_ext = k_stop (-x) likewise;
 *   - the chambers follow the sled, not the carriage: W_Q1 = S (x_sled + x01) within 1e-12 m³
 *     at every row (its mass p W / (R T) is the one pneu_circuit_chamber_mass reports);
 *   - the carriage's cycle is the article's: its rest position within 1e-6 m and its stop time
 *     within 1e-4 s of paper.json alone (the sled only adds states to the solver's error norm);
 *   - two identical sub-drives (sled and sled2, each its own chambers and restrictions) give
 *     identical trajectories, every row's x and v equal bit for bit;
 *   - the Jacobian's rows of the sled: dv'/dp_Q1 = S/m and dv'/dp_Q2 = -S/m (1e-12) and
 *     against central differences of the right-hand side (1e-6);
 *   - the brake's pad holds the body its port b names: with the brake on a slow sled, the sled
 *     is held (v = 0, x constant) from 50 ms after the brake engages to the end while the
 *     carriage, not held, creeps on (ends > 1 mm beyond the braked cycle's rest, not stopped);
 *     with the brake on the carriage, the article's cycle stops and the sled is still driven;
 *   - the model (the FMU's variables) names the sled's states x_sled, v_sled and its four
 *     indicators after it; the carriage keeps x, v as states 0 and 1.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "circuit/circuit.h"
#include "circuit/jacobian.h"
#include "pneudrive/model.h"
#include "pneudrive/pneudrive.h"
#include "test_util.h"


static void set(pneu_params *p, const char *assignment) {
  pneu_error err;
  if (pneu_params_set(p, assignment, &err) != PNEU_OK) fail_msg("%s: %s", assignment, err.message);
}

static const double SLED_MASS = 2.0, SLED_F_EXT = 20.0;

/* A sub-drive: body NAME between chambers NAME_1 (volume NAME.side1, fed from the supply) and
 * NAME_2 (NAME.side2, vented); swapped: its port a on NAME_2. */
static void add_sled(pneu_params *p, const char *name, int swapped) {
  char c1[24], c2[24], v1[40], v2[40], fill[24], vent[24], a[96];
  snprintf(c1, sizeof c1, "%s_1", name);
  snprintf(c2, sizeof c2, "%s_2", name);
  snprintf(v1, sizeof v1, "%s.side1", name);
  snprintf(v2, sizeof v2, "%s.side2", name);
  snprintf(fill, sizeof fill, "%s_fill", name);
  snprintf(vent, sizeof vent, "%s_vent", name);
  pneu_netlist_def *d = &p->netlist;
  pneu_component_def ch = test_comp(c1, "chamber", "", "", "");
  snprintf(ch.volume, sizeof ch.volume, "%s", v1);
  d->c[d->n++] = ch;
  ch = test_comp(c2, "chamber", "", "", "");
  snprintf(ch.volume, sizeof ch.volume, "%s", v2);
  d->c[d->n++] = ch;
  pneu_component_def r = test_comp(fill, "restriction", "Pm", c1, "valve.supply");
  snprintf(r.open, sizeof r.open, "open");
  d->c[d->n++] = r;
  r = test_comp(vent, "restriction", c2, "Pa", "valve.drain_fast");
  snprintf(r.open, sizeof r.open, "open");
  d->c[d->n++] = r;
  d->c[d->n++] = test_comp(name, "body", swapped ? c2 : c1, swapped ? c1 : c2, "carriage");
  snprintf(a, sizeof a, "netlist.%s.mass=%g kg", name, SLED_MASS);
  set(p, a);
  snprintf(a, sizeof a, "netlist.%s.F_ext=%g N", name, SLED_F_EXT);
  set(p, a);
  snprintf(a, sizeof a, "netlist.%s.F_coulomb=0 N", name);
  set(p, a);
  snprintf(a, sizeof a, "netlist.%s.F_static=0 N", name);
  set(p, a);
  snprintf(a, sizeof a, "netlist.%s.k_visc=100 N.s/m", name);
  set(p, a);
  snprintf(a, sizeof a, "netlist.%s.stop_damping=2000 N.s/m", name);
  set(p, a);
}

/* paper.json's drive, its reference netlist written out with the carriage and brake, plus
 * the sub-drives. */
static void drive(pneu_params *p, int sleds, int swapped) {
  load_example(p, "paper.json");
  pneu_netlist_reference(p->control.level, &p->netlist);
  p->netlist.c[p->netlist.n++] = test_comp("carriage", "body", "P1", "P2", "carriage");
  p->netlist.c[p->netlist.n++] = test_comp("brake", "brake", "P5", "carriage", "brake");
  if (sleds > 0) add_sled(p, "sled", swapped);
  if (sleds > 1) add_sled(p, "sled2", swapped);
  pneu_error err;
  if (pneu_params_validate(p, &err) != PNEU_OK) fail_msg("%s", err.message);
}

static int col(const pneu_trace *tr, const char *name) {
  const int k = pneu_trace_column_find(tr, name);
  if (k < 0) fail_msg("no column %s", name);
  return k;
}

/* The sled's end against its stop: the static force balance. */
static void balance(int swapped) {
  pneu_params p;
  drive(&p, 1, swapped);
  pneu_trace tr;
  pneu_result r;
  run_cycle(&p, &tr, &r);
  const double *last = pneu_trace_row(&tr, tr.rows - 1);
  const double x = last[col(&tr, "x_sled_m")], v = last[col(&tr, "v_sled_m_s")];
  const double p1 = last[col(&tr, "psled_1_Pa")], p2 = last[col(&tr, "psled_2_Pa")];
  const double S = PNEU_PI * p.cylinder.bore * p.cylinder.bore / 4, L = p.cylinder.stroke;
  const double k = p.carriage.stop_stiffness; /* the sled's own, copied from the group */
  /* Q1 (sled_1) is fed and Q2 vented either way; swapped, Q1 is on face b and pushes to -x */
  const double push = swapped ? S * (p1 - p2) + SLED_F_EXT : S * (p1 - p2) - SLED_F_EXT;
  const double deflection = swapped ? -x : x - L;
  print_message("sled %s: x %.9f m, v %.2e m/s, p1 %.1f Pa, p2 %.1f Pa, S dp -+ F %.4f N, "
                "k defl %.4f N\n", swapped ? "swapped" : "", x, v, p1, p2, push, k * deflection);
  assert_true(deflection > 0.0); /* on the stop */
  assert_close(push, k * deflection, 1e-4 * S * fabs(p1 - p2));
  assert_rel(p1, p.gas.p_supply, 1e-3);
  assert_rel(p2, p.gas.p_atm, 1e-3);
  pneu_trace_free(&tr);
}

static void static_force_balance(void **state) {
  (void)state;
  balance(0);
  balance(1);
}

static void chambers_follow_their_body(void **state) {
  (void)state;
  pneu_params p;
  drive(&p, 1, 0);
  pneu_circuit *c = malloc(sizeof *c);
  assert_non_null(c);
  pneu_circuit_init(c, &p);
  assert_int_equal(c->nbodies, 2);
  const int node = pneu_net_find_node(&c->net, "sled_1");
  assert_true(node >= 0);
  assert_int_equal(c->net.node[node].ch.ix, c->body[1].ix);
  assert_int_equal(c->net.node[pneu_net_find_node(&c->net, "P1")].ch.ix, c->L.x);
  pneu_trace tr;
  pneu_result r;
  run_cycle(&p, &tr, &r);
  const double S = c->body[1].S, x01 = p.cylinder.x01;
  double y[PNEU_MAX_STATES];
  pneu_circuit_initial(c, y);
  for (size_t i = 0; i < tr.rows; ++i) {
    const double *row = pneu_trace_row(&tr, i);
    y[c->body[1].ix] = row[col(&tr, "x_sled_m")];
    y[c->L.x] = row[PNEU_COL_X];
    double W, dW;
    pneu_net_volume(&c->net.node[node].ch, y, &W, &dW);
    assert_close(W, S * (row[col(&tr, "x_sled_m")] + x01), 1e-12);
  }
  pneu_trace_free(&tr);
  free(c);
}

static void carriage_unchanged(void **state) {
  (void)state;
  pneu_params alone, both;
  load_example(&alone, "paper.json");
  drive(&both, 1, 0);
  pneu_trace a, b;
  pneu_result ra, rb;
  run_cycle(&alone, &a, &ra);
  run_cycle(&both, &b, &rb);
  print_message("carriage: alone %.9f m at %.6f s, with the sled %.9f m at %.6f s\n", ra.x_stop,
                ra.t_stop, rb.x_stop, rb.t_stop);
  assert_true(ra.stopped && rb.stopped);
  assert_close(ra.x_stop, rb.x_stop, 1e-6);
  assert_close(ra.t_stop, rb.t_stop, 1e-4);
  pneu_trace_free(&a);
  pneu_trace_free(&b);
}

static void identical_subdrives(void **state) {
  (void)state;
  pneu_params p;
  drive(&p, 2, 0);
  pneu_trace tr;
  pneu_result r;
  run_cycle(&p, &tr, &r);
  const int x1 = col(&tr, "x_sled_m"), x2 = col(&tr, "x_sled2_m");
  const int v1 = col(&tr, "v_sled_m_s"), v2 = col(&tr, "v_sled2_m_s");
  double xmax = 0.0;
  for (size_t i = 0; i < tr.rows; ++i) {
    const double *row = pneu_trace_row(&tr, i);
    assert_true(row[x1] == row[x2]);
    assert_true(row[v1] == row[v2]);
    xmax = fmax(xmax, row[x1]);
  }
  assert_lt(0.9 * p.cylinder.stroke, xmax); /* they did travel the stroke */
  pneu_trace_free(&tr);
}

static void jacobian_rows(void **state) {
  (void)state;
  pneu_params p;
  drive(&p, 1, 0);
  pneu_circuit *c = malloc(sizeof *c);
  double *J = malloc(sizeof(double) * PNEU_MAX_STATES * PNEU_MAX_STATES);
  assert_non_null(c);
  assert_non_null(J);
  pneu_circuit_init(c, &p);
  double y[PNEU_MAX_STATES];
  pneu_circuit_initial(c, y);
  const pneu_cbody *xb = &c->body[1];
  y[xb->ix] = 0.2;
  y[xb->iv] = 0.5;
  y[xb->face_ip[0]] = 4e5;
  y[xb->face_ip[1]] = 2e5;
  c->m.body[1] = PNEU_BODY_SLIP_POS;
  c->m.contact[1] = 0;
  const int n = c->L.n;
  pneu_circuit_jacobian(c, 0.0, y, J);
  assert_rel(J[xb->iv * n + xb->face_ip[0]], c->body[1].S / SLED_MASS, 1e-12);
  assert_rel(J[xb->iv * n + xb->face_ip[1]], -c->body[1].S / SLED_MASS, 1e-12);
  const int cols[3] = {xb->face_ip[0], xb->face_ip[1], xb->iv};
  for (int j = 0; j < 3; ++j) {
    double yp[PNEU_MAX_STATES], ym[PNEU_MAX_STATES], fp[PNEU_MAX_STATES], fm[PNEU_MAX_STATES];
    memcpy(yp, y, sizeof yp);
    memcpy(ym, y, sizeof ym);
    const double h = 1e-6 * fmax(fabs(y[cols[j]]), 1.0);
    yp[cols[j]] += h;
    ym[cols[j]] -= h;
    pneu_circuit_rhs(c, 0.0, yp, fp);
    pneu_circuit_rhs(c, 0.0, ym, fm);
    assert_rel(J[xb->iv * n + cols[j]], (fp[xb->iv] - fm[xb->iv]) / (2 * h), 1e-6);
  }
  free(J);
  free(c);
}

/* The brake's pad holds the body its port b names: on the (slow) sled, the sled is held once
 * the brake engages and the carriage is not; on the carriage, the reverse. */
static void brake_holds_its_body(void **state) {
  (void)state;
  pneu_params on_carriage, on_sled;
  drive(&on_carriage, 1, 0);
  set(&on_carriage, "netlist.sled_fill.d=0.4 mm"); /* slow: still moving when D brakes */
  set(&on_carriage, "netlist.sled_vent.d=0.4 mm");
  on_sled = on_carriage;
  const int br = pneu_net_def_find(&on_sled.netlist, "brake");
  assert_true(br >= 0);
  snprintf(on_sled.netlist.c[br].b, sizeof on_sled.netlist.c[br].b, "sled");
  pneu_error err;
  if (pneu_params_validate(&on_sled, &err) != PNEU_OK) fail_msg("%s", err.message);
  pneu_trace a, b;
  pneu_result ra, rb;
  run_cycle(&on_carriage, &a, &ra);
  run_cycle(&on_sled, &b, &rb);
  const int xs = col(&a, "x_sled_m"), vs = col(&a, "v_sled_m_s");
  const double *ea = pneu_trace_row(&a, a.rows - 1), *eb = pneu_trace_row(&b, b.rows - 1);
  print_message("brake on the carriage: carriage %s at x %.6f m, sled v %.4f m/s; on the sled: "
                "carriage x %.6f m at %.3f s, sled v %.4f m/s, x %.6f m\n",
                ra.stopped ? "stopped" : "moving", ea[PNEU_COL_X], ea[vs], eb[PNEU_COL_X],
                eb[PNEU_COL_TIME], eb[vs], eb[xs]);
  assert_true(ra.stopped);            /* the article's cycle: the carriage braked */
  assert_lt(1e-3, ea[vs]);           /* the sled not held, still driven */
  assert_true(!rb.stopped);          /* the carriage, not held, creeps on to t_end */
  assert_lt(ea[PNEU_COL_X] + 1e-3, eb[PNEU_COL_X]);
  assert_true(eb[vs] == 0.0);        /* the sled held by the pad ... */
  int engaged = -1;                  /* ... from shortly after the brake engaged */
  for (size_t i = 0; i < b.rows && engaged < 0; ++i)
    if (pneu_trace_row(&b, i)[PNEU_COL_FBRAKE] > 0.0) engaged = (int)i;
  assert_true(engaged >= 0);
  const double t_hold = pneu_trace_row(&b, (size_t)engaged)[PNEU_COL_TIME] + 0.05;
  for (size_t i = (size_t)engaged; i < b.rows; ++i) {
    const double *row = pneu_trace_row(&b, i);
    if (row[PNEU_COL_TIME] >= t_hold) assert_true(row[vs] == 0.0 && row[xs] == eb[xs]);
  }
  pneu_trace_free(&a);
  pneu_trace_free(&b);
}

/* The model (the FMU's) names the sled's states and indicators after it. */
static void model_names(void **state) {
  (void)state;
  pneu_params p;
  drive(&p, 1, 0);
  pneu_model *m;
  pneu_error err;
  assert_int_equal(pneu_model_create(&m, &p, &err), PNEU_OK);
  int states = 0, indicators = 0;
  for (int i = 0; i < pneu_model_state_count(m); ++i)
    states += strcmp(pneu_model_state_name(m, i), "x_sled") == 0 ||
              strcmp(pneu_model_state_name(m, i), "v_sled") == 0;
  for (int i = 0; i < pneu_model_indicator_count(m); ++i)
    indicators += strncmp(pneu_model_indicator_name(m, i), "sled ", 5) == 0;
  assert_int_equal(states, 2);
  assert_int_equal(indicators, 4);
  assert_string_equal(pneu_model_state_name(m, 0), "x"); /* the carriage keeps x, v */
  assert_string_equal(pneu_model_state_name(m, 1), "v");
  pneu_model_destroy(m);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(static_force_balance), cmocka_unit_test(chambers_follow_their_body),
      cmocka_unit_test(carriage_unchanged), cmocka_unit_test(identical_subdrives),
      cmocka_unit_test(jacobian_rows), cmocka_unit_test(brake_holds_its_body),
      cmocka_unit_test(model_names)};
  return cmocka_run_group_tests(tests, NULL, NULL);
}
