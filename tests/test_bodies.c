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
 *     indicators after it; the carriage keeps x, v as states 0 and 1;
 *   - two brakes, each holding its own body: beside the article's brake on the carriage, a
 *     second one on the slow sled (pressure-applied, channel filled slowly; spring-applied,
 *     channel vented) holds the sled (v = 0, x constant to the end, for 100 ms at least, after
 *     it moved 1 mm and after its brake engaged) while the carriage's cycle is the article's
 *     (1e-6 m, 1e-4 s); its indicators (1, or its piston's 2) and piston states are its own;
 *   - the controller reads the body its port a names: with the sled as the first body and the
 *     carriage second, the PLC and the jet sensor naming the carriage give the article's cycle
 *     at both levels (1e-6 m, 1e-4 s), the result x_end is the carriage's column exactly and
 *     not the first body's; unnamed (the first body read), or with the jet sensor on the sled,
 *     the cycle is another (x_stop off by > 1 mm); the stepper's x is the carriage's and the
 *     plant's map names it.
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
  char c1[24], c2[24], vent[24], a[96];
  snprintf(c1, sizeof c1, "%s_1", name);
  snprintf(c2, sizeof c2, "%s_2", name);
  snprintf(vent, sizeof vent, "%s_vent", name);
  pneu_netlist_def *d = &p->netlist;
  test_cylinder_chambers(d, name);
  pneu_component_def r = test_comp(vent, "restriction", c2, "Pa", "valve.drain_fast");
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

/* The sled's end against its stop: the static force balance. */
static void balance(int swapped) {
  pneu_params p;
  drive(&p, 1, swapped);
  pneu_trace tr;
  pneu_result r;
  run_cycle(&p, &tr, &r);
  const double *last = pneu_trace_row(&tr, tr.rows - 1);
  const double x = last[test_col(&tr, "x_sled_m")], v = last[test_col(&tr, "v_sled_m_s")];
  const double p1 = last[test_col(&tr, "psled_1_Pa")], p2 = last[test_col(&tr, "psled_2_Pa")];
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
    y[c->body[1].ix] = row[test_col(&tr, "x_sled_m")];
    y[c->L.x] = row[PNEU_COL_X];
    double W, dW;
    pneu_net_volume(&c->net.node[node].ch, y, &W, &dW);
    assert_close(W, S * (row[test_col(&tr, "x_sled_m")] + x01), 1e-12);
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
  const int x1 = test_col(&tr, "x_sled_m"), x2 = test_col(&tr, "x_sled2_m");
  const int v1 = test_col(&tr, "v_sled_m_s"), v2 = test_col(&tr, "v_sled2_m_s");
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
  const int xs = test_col(&a, "x_sled_m"), vs = test_col(&a, "v_sled_m_s");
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

/* Two brakes, each holding its own body: the article's on the carriage (channel P5), "brake2"
 * on the slow sled (channel Q5 of volume brake2.channel, fed from the supply through a small
 * restriction: a pressure-applied brake; vented to the atmosphere: a spring-applied one). */
static void add_brake2(pneu_params *p, const char *type, const char *d_line) {
  pneu_netlist_def *d = &p->netlist;
  pneu_component_def ch = test_comp("Q5", "chamber", "", "", "");
  snprintf(ch.volume, sizeof ch.volume, "brake2.channel");
  d->c[d->n++] = ch;
  const int spring = strcmp(type, "spring") == 0;
  pneu_component_def r = test_comp("q5_line", "restriction", spring ? "Q5" : "Pm",
                                   spring ? "Pa" : "Q5", "valve.supply");
  snprintf(r.open, sizeof r.open, "open");
  d->c[d->n++] = r;
  d->c[d->n++] = test_comp("brake2", "brake", "Q5", "sled", "brake");
  char a[96];
  snprintf(a, sizeof a, "netlist.brake2.type=%s", type);
  set(p, a);
  snprintf(a, sizeof a, "netlist.q5_line.d=%s", d_line);
  set(p, a);
  pneu_error err;
  if (pneu_params_validate(p, &err) != PNEU_OK) fail_msg("%s", err.message);
}

static void two_brakes(const char *type, const char *d_line) {
  pneu_params one, two;
  drive(&one, 1, 0);
  set(&one, "netlist.sled_fill.d=0.4 mm"); /* slow: still moving at the end without its brake */
  set(&one, "netlist.sled_vent.d=0.4 mm");
  set(&one, "netlist.sled.bore=20 mm"); /* its own cylinder: a brake force above its drive */
  two = one;
  add_brake2(&two, type, d_line);
  pneu_trace a, b;
  pneu_result ra, rb;
  run_cycle(&one, &a, &ra);
  run_cycle(&two, &b, &rb);
  const int xs = test_col(&b, "x_sled_m"), vs = test_col(&b, "v_sled_m_s");
  const int fb = test_col(&b, "F_brake_brake2_N");
  const double *ea = pneu_trace_row(&a, a.rows - 1), *eb = pneu_trace_row(&b, b.rows - 1);
  int engaged = -1;
  for (size_t i = 0; i < b.rows && engaged < 0; ++i)
    if (pneu_trace_row(&b, i)[fb] > 0.0) engaged = (int)i;
  assert_true(engaged >= 0);
  const double t_eng = pneu_trace_row(&b, (size_t)engaged)[PNEU_COL_TIME];
  print_message("%s brake2: engaged at %.4f s, F %.1f N at the end; sled without it v %.4f m/s, "
                "with it v %g m/s at x %.6f m; carriage stop %.6f m at %.5f s vs %.6f m at "
                "%.5f s\n", type, t_eng, eb[fb], ea[test_col(&a, "v_sled_m_s")], eb[vs], eb[xs],
                rb.x_stop, rb.t_stop, ra.x_stop, ra.t_stop);
  assert_lt(1e-3, ea[test_col(&a, "v_sled_m_s")]); /* without its brake the sled is still driven */
  size_t last_moving = 0; /* with it the sled moves, then its pad holds it to the end */
  for (size_t i = 0; i < b.rows; ++i)
    if (pneu_trace_row(&b, i)[vs] != 0.0) last_moving = i;
  const double *held = pneu_trace_row(&b, last_moving + 1);
  print_message("  held from %.4f s (F_brake2 %.1f N) to %.4f s\n", held[PNEU_COL_TIME], held[fb],
                eb[PNEU_COL_TIME]);
  assert_true(last_moving + 1 < b.rows);
  assert_lt(held[PNEU_COL_TIME] + 0.1, eb[PNEU_COL_TIME]); /* held for 100 ms at least */
  assert_lt(t_eng, held[PNEU_COL_TIME]);                    /* after its brake engaged */
  assert_lt(0.0, held[fb]);
  assert_lt(1e-3, eb[xs]); /* it moved 1 mm at least before */
  for (size_t i = last_moving + 1; i < b.rows; ++i)
    assert_true(pneu_trace_row(&b, i)[xs] == eb[xs]);
  assert_lt(t_eng, rb.t_stop);                 /* engaged before the carriage's brake held it */
  assert_true(ra.stopped && rb.stopped);       /* the carriage's own brake stops its cycle */
  assert_close(rb.x_stop, ra.x_stop, 1e-6);
  assert_close(rb.t_stop, ra.t_stop, 1e-4);
  /* its own event, indicator and (spring) piston states, after its name */
  pneu_model *m;
  pneu_error err;
  assert_int_equal(pneu_model_create(&m, &two, &err), PNEU_OK);
  int named = 0, pistons = 0;
  for (int i = 0; i < pneu_model_indicator_count(m); ++i)
    named += strncmp(pneu_model_indicator_name(m, i), "brake2 ", 7) == 0;
  for (int i = 0; i < pneu_model_state_count(m); ++i)
    pistons += strcmp(pneu_model_state_name(m, i), "xt_brake2") == 0 ||
               strcmp(pneu_model_state_name(m, i), "vt_brake2") == 0;
  const int spring = strcmp(type, "spring") == 0;
  assert_int_equal(named, spring ? 2 : 1);
  assert_int_equal(pistons, spring ? 2 : 0);
  pneu_model_destroy(m);
  pneu_trace_free(&a);
  pneu_trace_free(&b);
}

static void two_brakes_each_holds_its_body(void **state) {
  (void)state;
  two_brakes("pressure", "0.4 mm"); /* filled slowly: the pad holds the sled once F_т > drive */
  two_brakes("spring", "1 mm");     /* vented: its piston moves onto the rail */
}

/* The article's drive with a sled as the netlist's FIRST body and the carriage second, the
 * controller (and, at the circuit level, the jet sensor) naming the body they read by their
 * port a, or not (then they read the first body, the sled). */
static void ctl_drive(pneu_params *p, const char *example, const char *read, const char *sense) {
  load_example(p, example);
  pneu_netlist_reference(p->control.level, &p->netlist);
  add_sled(p, "sled", 0); /* the first body */
  pneu_netlist_def *d = &p->netlist;
  d->c[d->n++] = test_comp("carriage", "body", "P1", "P2", "carriage");
  d->c[d->n++] = test_comp("brake", "brake", "P5", "carriage", "brake");
  int parts = 0; /* the reference netlist's PLC and jet sensor: their port a */
  for (int i = 0; i < d->n; ++i)
    if (strcmp(d->c[i].type, "plc") == 0 || strcmp(d->c[i].type, "jet_sensor") == 0) {
      snprintf(d->c[i].a, sizeof d->c[i].a, "%s", strcmp(d->c[i].type, "plc") ? sense : read);
      ++parts;
    }
  assert_int_equal(parts, 2);
  /* the carriage's chambers by its name: chambers 1 and 2 (the roles: p1_Pa, p2_Pa, the initial
   * state) are the sides of the body the controller reads, the sled's unless a names it */
  for (int i = 0; i < d->n; ++i)
    if (strncmp(d->c[i].volume, "cylinder.", 9) == 0) {
      char v[40];
      snprintf(v, sizeof v, "carriage.%s", d->c[i].volume + 9);
      snprintf(d->c[i].volume, sizeof d->c[i].volume, "%s", v);
    }
  pneu_error err;
  if (pneu_params_validate(p, &err) != PNEU_OK) fail_msg("%s", err.message);
}

static void ctl_level(const char *example) {
  pneu_params alone, named, first;
  load_example(&alone, example);
  ctl_drive(&named, example, "carriage", "carriage");
  ctl_drive(&first, example, "", "");
  pneu_trace ta, tb, tc;
  pneu_result ra, rb, rc;
  run_cycle(&alone, &ta, &ra);
  run_cycle(&named, &tb, &rb);
  run_cycle(&first, &tc, &rc);
  const double *eb = pneu_trace_row(&tb, tb.rows - 1);
  print_message("%s: alone x_stop %.9f m at %.6f s; reading the carriage (body 2) %.9f m at "
                "%.6f s, its column %.9f m, the sled's x_m %.6f m; reading the first body: "
                "%s, x_stop %.6f m\n", example, ra.x_stop, ra.t_stop, rb.x_stop, rb.t_stop,
                eb[test_col(&tb, "x_carriage_m")], eb[PNEU_COL_X],
                rc.stopped ? "stopped" : "not stopped", rc.x_stop);
  assert_true(ra.stopped && rb.stopped);
  assert_close(rb.x_stop, ra.x_stop, 1e-6); /* the article's cycle, on the body it names */
  assert_close(rb.t_stop, ra.t_stop, 1e-4);
  assert_close(rb.x_end, eb[test_col(&tb, "x_carriage_m")], 0.0); /* the result is that body's */
  assert_lt(1e-3, fabs(eb[PNEU_COL_X] - rb.x_end));          /* not the first body's */
  assert_lt(1e-3, fabs(rc.x_stop - ra.x_stop));               /* unnamed: the sled is read */
  /* the stepper (the plant's registers) gives that body's x and v, and names it in the map */
  pneu_params q = named; /* the sled starts mid-stroke: the outputs' x tells the two apart */
  set(&q, "netlist.sled.x_init=0.1 m");
  pneu_stepper *sp;
  pneu_error err;
  assert_int_equal(pneu_stepper_create(&sp, &q, &err), PNEU_OK);
  assert_string_equal(pneu_stepper_body(sp), "carriage");
  assert_int_equal(pneu_stepper_advance(sp, 0.01, &err), PNEU_OK);
  pneu_step_outputs o;
  pneu_stepper_outputs(sp, &o);
  print_message("  stepper: x %.6g m, v %.3g m/s (the carriage's; the sled starts at 0.1 m)\n",
                o.x, o.v);
  assert_lt(fabs(o.x), 1e-3);
  pneu_stepper_destroy(sp);
  /* the FMU's input F_ext is that body's force: the carriage's 20 N, not the sled's 35 N */
  pneu_params fq = named;
  set(&fq, "netlist.sled.F_ext=35 N");
  pneu_model *fm;
  assert_int_equal(pneu_model_create(&fm, &fq, &err), PNEU_OK);
  assert_close(pneu_model_get_input(fm, PNEU_INPUT_F_EXT), fq.carriage.F_ext, 0.0);
  assert_true(fq.carriage.F_ext != 35.0);
  pneu_model_destroy(fm);
  pneu_plant_options po;
  pneu_plant_default_options(&po);
  pneu_plant *pl;
  assert_int_equal(pneu_plant_create(&pl, &named, &po, &err), PNEU_OK);
  int said = 0;
  for (int i = 0; i < pneu_plant_map_count(pl); ++i) {
    pneu_plant_entry e;
    assert_int_equal(pneu_plant_map_entry(pl, i, &e), PNEU_OK);
    if (strcmp(e.name, "x") == 0) {
      assert_string_equal(e.desc, "body carriage position (the controller's)");
      ++said;
    }
  }
  assert_int_equal(said, 1);
  pneu_plant_destroy(pl);
  pneu_trace_free(&ta);
  pneu_trace_free(&tb);
  pneu_trace_free(&tc);
}

static void controller_reads_its_body(void **state) {
  (void)state;
  ctl_level("paper.json");
  ctl_level("paper_circuit.json");
  /* the jet sensor's nozzles follow the body its own port a names: on the sled, the PLC's
   * ДД sees no approach of the carriage and the cycle is not the article's */
  pneu_params alone, sensed_sled;
  load_example(&alone, "paper_circuit.json");
  ctl_drive(&sensed_sled, "paper_circuit.json", "carriage", "");
  pneu_trace ta, tb;
  pneu_result ra, rb;
  run_cycle(&alone, &ta, &ra);
  run_cycle(&sensed_sled, &tb, &rb);
  print_message("jet sensor on the sled: %s, x_stop %.6f m (alone %.6f m)\n",
                rb.stopped ? "stopped" : "not stopped", rb.x_stop, ra.x_stop);
  assert_lt(1e-3, fabs(rb.x_stop - ra.x_stop));
  pneu_trace_free(&ta);
  pneu_trace_free(&tb);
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
      cmocka_unit_test(two_brakes_each_holds_its_body), cmocka_unit_test(controller_reads_its_body),
      cmocka_unit_test(model_names)};
  return cmocka_run_group_tests(tests, NULL, NULL);
}
