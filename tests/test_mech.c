/*
 * Mechanics: the hybrid stick/slip body (src/mech/body.c), end stops and brake forces of the
 * carriage (eqs. 1-3), spool travel between its stops (eqs. 17-20), and a carriage that stays
 * stuck below its breakaway force.
 */
#include "pneudrive/pneudrive.h"
#include "test_util.h"

#include <string.h>

#include "circuit/circuit.h"
#include "mech/body.h"
#include "pneudrive/pneudrive.h"

static const pneu_body carriage = {.mass = 6, .k_visc = 320, .F_coulomb = 5, .F_static = 8,
                                   .rigid = 0};
static const pneu_body spool = {.mass = 0.05, .k_visc = 10, .F_coulomb = 1, .F_static = 1,
                                .x_lo = 0, .x_hi = 0.003, .rigid = 1};

/* Slip: m a = F - k v -+ (F_c + F_x); held modes do not accelerate. */
static void body_accel_closed_form(void **state) {
  (void)state;
  assert_close(pneu_body_accel(&carriage, PNEU_BODY_SLIP_POS, 0.5, 300, 40),
               (300 - 320 * 0.5 - 5 - 40) / 6.0, 1e-12);
  assert_close(pneu_body_accel(&carriage, PNEU_BODY_SLIP_NEG, -0.5, -300, 40),
               (-300 + 320 * 0.5 + 5 + 40) / 6.0, 1e-12);
  assert_close(pneu_body_accel(&carriage, PNEU_BODY_STICK, 0, 7.9, 0), 0, 0);
  assert_close(pneu_body_accel(&spool, PNEU_BODY_AT_HI, 0, 50, 0), 0, 0);
}

/* Breakaway: a stuck body's indicators change sign exactly at F = ±(F_s + F_x). */
static void body_breakaway_threshold(void **state) {
  (void)state;
  double g[2];
  pneu_body_roots(&carriage, PNEU_BODY_STICK, 0.1, 0, 7.999, 0, g);
  assert_lt(g[0], 0);
  assert_lt(0, g[1]);
  pneu_body_roots(&carriage, PNEU_BODY_STICK, 0.1, 0, 8.001, 0, g);
  assert_lt(0, g[0]);
  pneu_body_roots(&carriage, PNEU_BODY_STICK, 0.1, 0, -8.001, 0, g);
  assert_lt(g[1], 0);
  /* the brake adds to the breakaway force */
  pneu_body_roots(&carriage, PNEU_BODY_STICK, 0.1, 0, 100, 250, g);
  assert_lt(g[0], 0);
  assert_int_equal(pneu_body_rest_mode(&carriage, 0.1, 7.9, 0), PNEU_BODY_STICK);
  assert_int_equal(pneu_body_rest_mode(&carriage, 0.1, 8.1, 0), PNEU_BODY_SLIP_POS);
  assert_int_equal(pneu_body_rest_mode(&carriage, 0.1, -8.1, 0), PNEU_BODY_SLIP_NEG);
}

/* Speed reversal: sticks when |F| <= F_s, else slips the other way; speed projected to 0. */
static void body_reversal(void **state) {
  (void)state;
  double x = 0.2, v = -1e-9;
  int m = pneu_body_transition(&carriage, PNEU_BODY_SLIP_POS, 0, &x, &v, 3.0, 0);
  assert_int_equal(m, PNEU_BODY_STICK);
  assert_close(v, 0, 0);
  v = -1e-9;
  m = pneu_body_transition(&carriage, PNEU_BODY_SLIP_POS, 0, &x, &v, -20.0, 0);
  assert_int_equal(m, PNEU_BODY_SLIP_NEG);
}

/* Rigid stops: inelastic impact onto the stop, leaves only when pushed away beyond F_s. */
static void spool_stops(void **state) {
  (void)state;
  double x = 0.0030001, v = 0.4, g[2];
  int m = pneu_body_transition(&spool, PNEU_BODY_SLIP_POS, 1, &x, &v, 10, 0);
  assert_int_equal(m, PNEU_BODY_AT_HI);
  assert_close(x, 0.003, 0);
  assert_close(v, 0, 0);
  pneu_body_roots(&spool, PNEU_BODY_AT_HI, x, 0, -0.5, 0, g); /* pulled back less than F_s */
  assert_lt(0, g[0]);
  pneu_body_roots(&spool, PNEU_BODY_AT_HI, x, 0, -1.5, 0, g);
  assert_lt(g[0], 0);
  pneu_body_roots(&spool, PNEU_BODY_SLIP_NEG, 0.001, -0.2, -5, 0, g);
  assert_close(g[1], 0.001, 1e-15); /* distance to the low stop */
}

/* End stop: in contact the stop pushes back with c·penetration (+ damping); eq. (1) listing. */
static void end_stop_force(void **state) {
  (void)state;
  pneu_params p;
  load_example(&p, "paper.json");
  pneu_circuit c;
  pneu_circuit_init(&c, &p);
  double y[PNEU_MAX_STATES];
  pneu_circuit_initial(&c, y);
  /* at rest on the low stop in static equilibrium: x0 = -(F_вн - S(P1 - P2))/c */
  assert_close(y[c.L.x], -p.carriage.F_ext / p.carriage.stop_stiffness, 1e-15);
  assert_int_equal(c.m.contact[0], -1);
  pneu_eval e;
  pneu_circuit_eval(&c, y, &e);
  assert_close(e.F_body[0], 0.0, 1e-12);
  /* pressed into the high stop by 1 mm at rest */
  c.m.contact[0] = 1;
  y[c.L.x] = p.cylinder.stroke + 1e-3;
  y[c.L.v] = 0;
  y[c.role_ip[PNEU_ROLE_SIDE1]] = 5e5;
  y[c.role_ip[PNEU_ROLE_SIDE2]] = 2e5;
  pneu_circuit_eval(&c, y, &e);
  assert_close(e.F_body[0], c.body[0].S * 3e5 - p.carriage.F_ext - p.carriage.stop_stiffness * 1e-3, 1e-9);
}

/* Brake forces: pressure-applied k_т (P5 - p_a) S_т (listing); spring-applied μ c_пр.т x_0т at
 * contact with the brake chamber vented (eq. 2). */
static void brake_force(void **state) {
  (void)state;
  pneu_params p;
  load_example(&p, "paper.json");
  pneu_circuit c;
  pneu_circuit_init(&c, &p);
  double y[PNEU_MAX_STATES];
  pneu_circuit_initial(&c, y);
  y[c.role_ip[PNEU_ROLE_BRAKE]] = p.gas.p_supply;
  c.m.alpha[0] = 1;
  pneu_eval e;
  pneu_circuit_eval(&c, y, &e);
  assert_close(e.F_brake[0], p.brake.k_t * (p.gas.p_supply - p.gas.p_atm) * c.brake[0].St, 1e-9);

  p.brake.type = PNEU_BRAKE_SPRING;
  pneu_circuit_init(&c, &p);
  pneu_circuit_initial(&c, y);
  assert_int_equal(c.m.piston[0], PNEU_BODY_AT_HI); /* starts released, pressurised */
  assert_int_equal(c.m.alpha[0], 0);
  c.m.piston[0] = PNEU_BODY_AT_LO;
  y[c.L.xt] = 0;
  y[c.role_ip[PNEU_ROLE_BRAKE]] = p.gas.p_atm;
  pneu_circuit_eval(&c, y, &e);
  assert_close(e.F_brake[0], p.brake.mu * p.brake.spring_rate * p.brake.x0, 1e-9);
}

/* Below breakaway the carriage stays stuck: supply so low that S(p_м - p_a) - F_вн < F_s. */
static void stuck_below_breakaway(void **state) {
  (void)state;
  pneu_params p;
  load_example(&p, "paper.json");
  p.gas.p_supply = 1.3e5;
  p.carriage.F_ext = 0;
  p.carriage.F_static = 1.2 * (p.gas.p_supply - p.gas.p_atm) * 3.14159265 * 0.02 * 0.02;
  p.carriage.F_coulomb = p.carriage.F_static;
  p.sim.t_end = 0.5;
  pneu_error err;
  pneu_sim *s;
  assert_int_equal(pneu_sim_create(&s, &p, &err), PNEU_OK);
  pneu_trace tr;
  pneu_trace_init(&tr);
  pneu_result r;
  assert_int_equal(pneu_sim_run(s, &tr, &r, &err), PNEU_OK);
  double x0 = pneu_trace_row(&tr, 0)[PNEU_COL_X];
  for (size_t i = 0; i < tr.rows; ++i) {
    assert_close(pneu_trace_row(&tr, i)[PNEU_COL_X], x0, 1e-12);
    assert_close(pneu_trace_row(&tr, i)[PNEU_COL_V], 0.0, 1e-12);
  }
  /* P1 did rise to the supply: the force was there, friction held it */
  assert_close(pneu_trace_row(&tr, tr.rows - 1)[PNEU_COL_P1], p.gas.p_supply, 1e3);
  /* and with 10 % less breakaway force it moves */
  p.carriage.F_static = p.carriage.F_coulomb = 0.9 * (p.gas.p_supply - p.gas.p_atm) * 3.14159265 * 0.02 * 0.02;
  assert_int_equal(pneu_sim_set_params(s, &p, &err), PNEU_OK);
  assert_int_equal(pneu_sim_run(s, &tr, &r, &err), PNEU_OK);
  assert_lt(x0 + 1e-3, pneu_trace_row(&tr, tr.rows - 1)[PNEU_COL_X]);
  pneu_trace_free(&tr);
  pneu_sim_destroy(s);
}

/* Circuit level: spool 2 travels from its rest stop to its open stop when energised, never
 * leaves [0, stroke], and returns to rest after D de-energises it. */
static void spool_travel(void **state) {
  (void)state;
  pneu_params p;
  load_example(&p, "paper.json");
  p.control.level = PNEU_LEVEL_CIRCUIT;
  pneu_trace tr;
  pneu_result r;
  run_cycle(&p, &tr, &r);
  const double stroke = p.control.spool2.stroke;
  int reached_open = 0;
  for (size_t i = 0; i < tr.rows; ++i) {
    const double *row = pneu_trace_row(&tr, i);
    assert_lt(-1e-12, row[PNEU_COL_XS2]);
    assert_lt(row[PNEU_COL_XS2], stroke + 1e-12);
    if (row[PNEU_COL_TIME] < r.t_cmd[3] && fabs(row[PNEU_COL_XS2] - stroke) < 1e-12) reached_open = 1;
  }
  assert_true(reached_open);
  assert_close(pneu_trace_row(&tr, tr.rows - 1)[PNEU_COL_XS2], 0.0, 1e-12);
  pneu_trace_free(&tr);
}

/* Driven into the high end stop at speed: the contact is located (an event), the stop spring
 * limits the penetration to about v·sqrt(m/c), and the carriage comes to rest against it. */
static void end_stop_contact_located(void **state) {
  (void)state;
  pneu_params p;
  load_example(&p, "paper.json");
  p.control.x_slow = 0.395;
  p.control.x_brake = 0.399;
  p.control.x_close = p.control.x_target = p.cylinder.stroke;
  pneu_trace tr;
  pneu_result r;
  run_cycle(&p, &tr, &r);
  int contacts = 0;
  double v_hit = 0;
  for (size_t i = 0; i < tr.nevents; ++i)
    if (tr.events[i].kind == PNEU_EVENT_STOP && strstr(tr.events[i].what, "contact") &&
        tr.events[i].x > 0.2) {
      ++contacts;
      assert_close(tr.events[i].x, p.cylinder.stroke, 1e-9); /* located on the stop */
      if (v_hit == 0) v_hit = tr.events[i].v;
    }
  assert_true(contacts >= 1);
  double x_max = 0;
  for (size_t i = 0; i < tr.rows; ++i) x_max = fmax(x_max, pneu_trace_row(&tr, i)[PNEU_COL_X]);
  const double pen = x_max - p.cylinder.stroke;
  assert_lt(0, pen);
  assert_lt(pen, 1.5 * v_hit * sqrt(p.carriage.mass / p.carriage.stop_stiffness) + 1e-4);
  assert_true(r.stopped);
  pneu_trace_free(&tr);
}

/* One set of mode names (pneu_body_mode_name) for the event log and the failure messages: five
 * distinct names, "?" beyond; every body event of a circuit-level cycle (carriage, spools) reads
 * "WHO: OLD -> NEW" in exactly those words. */
static void mode_names_are_the_log_words(void **state) {
  (void)state;
  const char *names[5];
  for (int m = 0; m < 5; ++m) {
    names[m] = pneu_body_mode_name(m);
    assert_string_not_equal(names[m], "?");
    for (int k = 0; k < m; ++k) assert_string_not_equal(names[m], names[k]);
  }
  assert_string_equal(pneu_body_mode_name(PNEU_BODY_STICK), "stuck");
  assert_string_equal(pneu_body_mode_name(-1), "?");
  assert_string_equal(pneu_body_mode_name(5), "?");
  pneu_params p;
  load_example(&p, "paper_circuit.json");
  pneu_trace tr;
  pneu_result r;
  run_cycle(&p, &tr, &r);
  int seen = 0;
  for (size_t i = 0; i < tr.nevents; ++i) {
    const pneu_event *e = &tr.events[i];
    if (e->kind != PNEU_EVENT_FRICTION && e->kind != PNEU_EVENT_SPOOL) continue;
    const char *colon = strstr(e->what, ": "), *arrow = strstr(e->what, " -> ");
    if (!colon || !arrow) continue; /* e.g. a check valve's "opened"/"closed" */
    int from = -1, to = -1;
    for (int m = 0; m < 5; ++m) {
      const size_t n = strlen(names[m]);
      if ((size_t)(arrow - colon - 2) == n && strncmp(colon + 2, names[m], n) == 0) from = m;
      if (strcmp(arrow + 4, names[m]) == 0) to = m;
    }
    if (from < 0 || to < 0) fail_msg("event \"%s\" uses other words", e->what);
    ++seen;
  }
  print_message("%d body events, all in pneu_body_mode_name's words\n", seen);
  assert_true(seen >= 4);
  pneu_trace_free(&tr);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(body_accel_closed_form), cmocka_unit_test(body_breakaway_threshold),
      cmocka_unit_test(body_reversal),          cmocka_unit_test(spool_stops),
      cmocka_unit_test(end_stop_force),         cmocka_unit_test(brake_force),
      cmocka_unit_test(stuck_below_breakaway),  cmocka_unit_test(spool_travel),
      cmocka_unit_test(end_stop_contact_located), cmocka_unit_test(mode_names_are_the_log_words),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
