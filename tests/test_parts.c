/*
 * The parts that set openings are components of the netlist (issue 23, item 3; parts.h): the
 * distributors Р1-Р3, the proportional Р2, the jet sensor СА and the PLC are types of the
 * registry with their ports, and a restriction's "open": "PART.PORT" names a component and its
 * type's port. Facts checked:
 *   - the article's drive with every part renamed (R1 -> V1, R2 -> V2, R3 -> V3, SA -> jet,
 *     PLC -> cpu) and its restrictions' sources renamed with them is the same drive: the same
 *     rows, every column equal to the last bit (a tolerance of 0, tighter than the brief's
 *     1e-12), the same events, at the program level, the circuit level (spools) and with the
 *     proportional Р2 (strategy afe);
 *   - the same netlist without its parts (the article's added implicitly, the old form) is the
 *     same drive too;
 *   - the description (pneudrive/netlist.h) lists each part under its netlist name, with its
 *     type's label and every port of its type's descriptor (pneu_netlist_source_info), and joins
 *     each restriction's "open" to the port it names; the renamed R2 appears as V2, R2 not at all;
 *   - the stepper's commands are named after the part that sets them (V1.sensor, not R1.sensor),
 *     and the proportional valve's events after it ("F: switch, V2 to u = -1");
 *   - the spools are the parts' own (parts.h, spools.c): with the parts renamed the circuit has
 *     the same states under the same names (xs1 ... vs4, the FMI variables), each spool named
 *     after its part in the events and the description (V2.spool, V2.drain_spool);
 *   - a part's spool face is the chamber its port names: Р3 with "a": "Pz", a pilot chamber of
 *     another name and volume law fed by the pilot solenoid, brakes as the article's drive does
 *     (within the integration's tolerance: one state more); the same netlist without the port
 *     (the face by its role, the pilot channel Py, now fed by nothing) never moves spool 3, so
 *     the carriage is never braked;
 *   - a second main distributor gets spools of its own (states xs_V2b.spool, vs_..., columns of
 *     their own xs_V2b_spool_m, xs_V2b_drain_spool_m), driven by the same command as R2's: pushed
 *     by the same force as spool 2, travelling with it within 1e-9 of the stroke;
 *   - the labels name the parts, not the article: with every part renamed, the model's event
 *     indicators read "cpu B (slow down)", "V3.spool: ...", the proportional valve's "proportional
 *     V2: ...", the stepper's circuit-level commands "V2 energised: ...", and none says R1, R2, R3,
 *     PLC, Р1, Р2 or Р3;
 *   - a part type whose port follows a spool it does not declare is refused at registration;
 *   - the pressure sensor ДД reads the chambers its ports name (pressure_sensor_by_ports);
 *   - the jet sensor's lines are the chambers Р2's drain-device ports a, b name, whatever their
 *     names and volume laws (jet_sensor_lines_by_port); the old volume key only where no port
 *     names one.
 */
#include "pneudrive/pneudrive.h"
#include "test_util.h"

#include <math.h>
#include <string.h>

#include "circuit/circuit.h"
#include "circuit/netlist.h"
#include "circuit/types.h"

static const char *const from[] = {"R1", "R2", "R3", "SA", "PLC"};
static const char *const to[] = {"V1", "V2", "V3", "jet", "cpu"};

/* s renamed: a part's name, or the part of a source "PART.PORT". */
static void rename_part(char *s, size_t n) {
  for (size_t k = 0; k < sizeof from / sizeof from[0]; ++k) {
    const size_t len = strlen(from[k]);
    if (strcmp(s, from[k]) == 0 || (strncmp(s, from[k], len) == 0 && s[len] == '.')) {
      char out[64];
      snprintf(out, sizeof out, "%s%.40s", to[k], s + len);
      snprintf(s, n, "%.*s", (int)(n - 1), out);
      return;
    }
  }
}

static int is_part(const pneu_component_def *c) {
  for (size_t k = 0; k < sizeof from / sizeof from[0]; ++k)
    if (strcmp(c->name, from[k]) == 0) return 1;
  return 0;
}

static void same_trace(const pneu_params *p, const pneu_params *q) {
  pneu_trace a, b;
  pneu_result ra, rb;
  run_cycle(p, &a, &ra);
  run_cycle(q, &b, &rb);
  assert_int_equal(pneu_trace_ncols(&a), pneu_trace_ncols(&b));
  assert_int_equal(a.rows, b.rows);
  assert_true(a.rows > 100);
  for (size_t k = 0; k < a.rows * (size_t)pneu_trace_ncols(&a); ++k)
    assert_true(a.data[k] == b.data[k]);
  assert_int_equal(a.nevents, b.nevents);
  for (size_t k = 0; k < a.nevents; ++k) {
    assert_true(a.events[k].t == b.events[k].t);
    assert_int_equal(a.events[k].kind, b.events[k].kind);
  }
  assert_true(ra.stopped && rb.stopped);
  pneu_trace_free(&a);
  pneu_trace_free(&b);
}

/* p's reference netlist (of its level, or the proportional one) with its parts renamed into q,
 * and without its parts into old. */
static void variants(const pneu_params *p, int prop, pneu_params *q, pneu_params *old) {
  *q = *p;
  if (prop)
    pneu_netlist_reference_prop(&q->netlist);
  else
    pneu_netlist_reference(p->control.level, &q->netlist);
  *old = *q;
  old->netlist.n = 0;
  int nparts = 0;
  for (int i = 0; i < q->netlist.n; ++i) {
    pneu_component_def *c = &q->netlist.c[i];
    if (is_part(c))
      ++nparts;
    else
      old->netlist.c[old->netlist.n++] = *c;
    rename_part(c->name, sizeof c->name);
    rename_part(c->open, sizeof c->open);
  }
  assert_int_equal(nparts, 5); /* the reference netlists declare the article's five parts */
  pneu_error err;
  assert_int_equal(pneu_params_validate(q, &err), PNEU_OK);
  assert_int_equal(pneu_params_validate(old, &err), PNEU_OK);
}

/* 1 if an event of a cycle of p says what. */
static int has_event(const pneu_params *p, const char *what) {
  pneu_trace tr;
  pneu_result r;
  run_cycle(p, &tr, &r);
  int found = 0;
  for (size_t k = 0; k < tr.nevents; ++k) found |= strcmp(tr.events[k].what, what) == 0;
  pneu_trace_free(&tr);
  return found;
}

static void renamed(const char *example, int level, int prop) {
  pneu_params p, q, old;
  load_example(&p, example);
  p.control.level = level;
  p.netlist.n = 0; /* the reference netlist */
  variants(&p, prop, &q, &old);
  same_trace(&p, &q);
  same_trace(&p, &old);
  if (prop) { /* the proportional valve's events name it */
    assert_true(has_event(&p, "F: switch, R2 to u = -1"));
    assert_true(has_event(&q, "F: switch, V2 to u = -1"));
    assert_true(has_event(&q, "V2: spool at u = -1"));
    assert_false(has_event(&q, "F: switch, R2 to u = -1"));
  }
}

static void renamed_program(void **state) {
  (void)state;
  renamed("paper.json", PNEU_LEVEL_PROGRAM, 0);
}

static void renamed_circuit(void **state) {
  (void)state;
  renamed("paper_circuit.json", PNEU_LEVEL_CIRCUIT, 0);
  pneu_params p, q, old;
  load_example(&p, "paper_circuit.json");
  p.netlist.n = 0;
  variants(&p, 0, &q, &old);
  static pneu_circuit a, b; /* the same states, the same names */
  pneu_circuit_init(&a, &p);
  pneu_circuit_init(&b, &q);
  assert_int_equal(a.L.n, b.L.n);
  for (int i = 0; i < a.L.n; ++i) assert_string_equal(a.state_name[i], b.state_name[i]);
  assert_int_equal(b.nspools, 4);
  static const char *const xs[] = {"xs1", "xs2", "xs3", "xs4"};
  static const char *const who[] = {"V1.spool", "V2.spool", "V3.spool", "V2.drain_spool"};
  for (int i = 0; i < 4; ++i) {
    assert_string_equal(b.state_name[b.L.xs[i]], xs[i]);
    assert_string_equal(b.spool_def[i].who, who[i]);
    assert_int_equal(b.col_spool[i], i);
  }
  int named = 0; /* the events name the spools after their parts */
  pneu_trace tr;
  pneu_result r;
  run_cycle(&q, &tr, &r);
  for (size_t k = 0; k < tr.nevents; ++k) {
    assert_null(strstr(tr.events[k].what, "R2."));
    named += strncmp(tr.events[k].what, "V3.spool: ", 10) == 0;
  }
  assert_true(named >= 1);
  pneu_trace_free(&tr);
}

/* The article's circuit-level netlist of p with its pilot channel Py renamed Pz and given the
 * volume law of valve.exhaust_volume (set to sensor.pilot_volume): no chamber has the pilot
 * volume. with_port: R3's port a names Pz (its spool's face +, the pilot role), else R3 names
 * no port; idle_py: a chamber Py of the pilot volume is added, joined to nothing. */
static void pilot_moved(const pneu_params *p, pneu_params *q, int with_port, int idle_py) {
  *q = *p;
  q->valve.exhaust_volume = p->sensor.pilot_volume;
  pneu_netlist_reference(PNEU_LEVEL_CIRCUIT, &q->netlist);
  pneu_netlist_def *d = &q->netlist;
  for (int i = 0; i < d->n; ++i) {
    pneu_component_def *c = &d->c[i];
    if (strcmp(c->name, "Py") == 0) {
      snprintf(c->name, sizeof c->name, "Pz");
      snprintf(c->volume, sizeof c->volume, "valve.exhaust_volume");
    }
    if (strcmp(c->a, "Py") == 0) snprintf(c->a, sizeof c->a, "Pz");
    if (strcmp(c->b, "Py") == 0) snprintf(c->b, sizeof c->b, "Pz");
    if (strcmp(c->name, "R3") == 0) snprintf(c->a, sizeof c->a, "%s", with_port ? "Pz" : "");
  }
  if (!idle_py) return;
  pneu_component_def *py = &d->c[d->n++];
  memset(py, 0, sizeof *py);
  snprintf(py->name, sizeof py->name, "Py");
  snprintf(py->type, sizeof py->type, "chamber");
  snprintf(py->volume, sizeof py->volume, "sensor.pilot_volume");
}

static void spool_face_from_port(void **state) {
  (void)state;
  pneu_params p, q, bare, none;
  load_example(&p, "paper_circuit.json");
  pilot_moved(&p, &q, 1, 0);
  pilot_moved(&p, &bare, 0, 1);
  pilot_moved(&p, &none, 0, 0);
  pneu_error err;
  if (pneu_params_validate(&q, &err) != PNEU_OK) fail_msg("%s", err.message);
  if (pneu_params_validate(&bare, &err) != PNEU_OK) fail_msg("%s", err.message);
  /* without the port and without a pilot channel spool 3 has no face: an error */
  assert_int_equal(pneu_params_validate(&none, &err), PNEU_ECONSIST);
  assert_non_null(strstr(err.message, "sensor.pilot_volume"));
  pneu_trace a, b, c;
  pneu_result ra, rb, rc;
  run_cycle(&p, &a, &ra);
  run_cycle(&q, &b, &rb);
  run_cycle(&bare, &c, &rc);
  /* the same drive, to the last bit, in every standard column: the pilot role is the chamber
   * R3's port names (netbuild.c, roles by port), so Pz fills py_Pa and has no column of its own */
  assert_int_equal(pneu_trace_ncols(&b), PNEU_COL_COUNT);
  assert_int_equal(pneu_trace_column_find(&b, "pPz_Pa"), -1);
  assert_int_equal(a.rows, b.rows);
  for (size_t i = 0; i < a.rows; ++i) {
    const double *ra_ = pneu_trace_row(&a, i), *rb_ = pneu_trace_row(&b, i);
    for (int k = 0; k < PNEU_COL_COUNT; ++k) assert_true(ra_[k] == rb_[k]);
  }
  assert_true(ra.stopped && rb.stopped && ra.x_stop == rb.x_stop);
  /* without the port the face is the role's chamber Py, which nothing fills: spool 3 rests, the
   * brake is never applied */
  for (size_t i = 0; i < c.rows; ++i) {
    assert_true(pneu_trace_row(&c, i)[PNEU_COL_XS3] == 0.0);
    assert_true(pneu_trace_row(&c, i)[PNEU_COL_FBRAKE] == 0.0);
  }
  assert_false(rc.stopped);
  pneu_trace_free(&a);
  pneu_trace_free(&b);
  pneu_trace_free(&c);
}

/* A second main distributor V2b, its supply port opening a second supply restriction: its own
 * two spools after the article's four, named after it, without standard columns; its main spool
 * follows the same command as spool 2 with the same parameters, so it moves as spool 2 does. */
static void second_distributor(void **state) {
  (void)state;
  pneu_params p;
  load_example(&p, "paper_circuit.json");
  pneu_netlist_reference(PNEU_LEVEL_CIRCUIT, &p.netlist);
  pneu_netlist_def *d = &p.netlist;
  pneu_component_def *v = &d->c[d->n++], *r = &d->c[d->n++];
  memset(v, 0, sizeof *v);
  snprintf(v->name, sizeof v->name, "V2b");
  snprintf(v->type, sizeof v->type, "main_valve");
  *r = d->c[pneu_net_def_find(d, "supply")];
  snprintf(r->name, sizeof r->name, "supply2");
  snprintf(r->open, sizeof r->open, "V2b.supply");
  snprintf(r->params, sizeof r->params, "valve.pilot"); /* a small one */
  pneu_error err;
  if (pneu_params_validate(&p, &err) != PNEU_OK) fail_msg("%s", err.message);
  static pneu_circuit c;
  pneu_circuit_init(&c, &p);
  assert_int_equal(c.nspools, 6);
  assert_string_equal(c.state_name[c.L.xs[4]], "xs_V2b.spool");
  assert_string_equal(c.state_name[c.L.vs[5]], "vs_V2b.drain_spool");
  for (int k = 0; k < 4; ++k) assert_int_equal(c.col_spool[k], k); /* R1, R2, R3, R2's drain */
  pneu_sim *s = NULL;
  assert_int_equal(pneu_sim_create(&s, &p, &err), PNEU_OK);
  pneu_trace tr;
  pneu_result res;
  pneu_trace_init(&tr);
  assert_int_equal(pneu_sim_run(s, &tr, &res, &err), PNEU_OK);
  pneu_sim_destroy(s);
  assert_true(res.stopped);
  /* its spools' own columns (no standard one): V2b's spool travels as spool 2 does (the same
   * command, parameters and start), its drain spool as R2's (both on P3 - P4) */
  assert_int_equal(pneu_trace_ncols(&tr), PNEU_COL_COUNT + 2);
  const int xs = pneu_trace_column_find(&tr, "xs_V2b_spool_m");
  const int xd = pneu_trace_column_find(&tr, "xs_V2b_drain_spool_m");
  assert_true(xs >= PNEU_COL_COUNT && xd >= PNEU_COL_COUNT);
  double travel = 0.0;
  for (size_t i = 0; i < tr.rows; ++i) {
    const double *row = pneu_trace_row(&tr, i);
    assert_close(row[xs], row[PNEU_COL_XS2], 1e-9 * p.control.spool2.stroke);
    assert_close(row[xd], row[PNEU_COL_XS4], 1e-9 * p.control.spool4.stroke);
    travel = fmax(travel, row[xs]);
  }
  assert_close(travel, p.control.spool2.stroke, 1e-12); /* it did travel, to its stop */
  pneu_trace_free(&tr);
  /* the forces with R2 energised: V2b's spool is pushed as spool 2 is (F_em - preload > 0),
   * its drain spool as R2's (on P3 - P4 both) */
  double y[PNEU_MAX_STATES];
  pneu_circuit_initial(&c, y);
  c.m.plc.supply = 1;
  y[c.role_ip[PNEU_ROLE_SENSOR1]] += 1e4;
  static pneu_eval e;
  pneu_circuit_eval(&c, y, &e);
  assert_true(e.F_spool[1] > 0.0);
  assert_true(e.F_spool[4] == e.F_spool[1]);
  assert_true(e.F_spool[5] == e.F_spool[3]);
  assert_true(e.F_spool[3] != -p.control.spool4.preload); /* P3 - P4 acts on it */
}

/* The pressure sensor ДД reads the chambers its ports name (pressuresensor.c). The article's
 * (data/netlist/circuit.json: a P3, b P4, the jet sensor's lines) is what the circuit reads; the
 * same netlist without it (an older file: the compatibility rule reads the lines by their
 * volumes) is the same drive, to the last bit; with its ports on P1 and P2 the PLC's inputs are
 * P1 - P2 and P2 - p_a, exactly. */
static void pressure_sensor_by_ports(void **state) {
  (void)state;
  pneu_params p, q, old;
  load_example(&p, "paper_circuit.json");
  p.netlist.n = 0;
  q = p;
  pneu_netlist_reference(PNEU_LEVEL_CIRCUIT, &q.netlist);
  const int dd = pneu_net_def_find(&q.netlist, "DD");
  assert_true(dd >= 0);
  assert_string_equal(q.netlist.c[dd].type, "pressure_sensor");
  assert_string_equal(q.netlist.c[dd].a, "P3");
  assert_string_equal(q.netlist.c[dd].b, "P4");
  static pneu_circuit c;
  pneu_circuit_init(&c, &q);
  assert_int_equal(c.dd_ip[0], pneu_circuit_pressure_state(&c, "P3"));
  assert_int_equal(c.dd_ip[1], pneu_circuit_pressure_state(&c, "P4"));
  old = q;
  old.netlist.c[dd] = old.netlist.c[--old.netlist.n]; /* the last: DD itself */
  assert_int_equal(pneu_net_def_find(&old.netlist, "DD"), -1);
  pneu_error err;
  assert_int_equal(pneu_params_validate(&old, &err), PNEU_OK);
  same_trace(&p, &old);
  snprintf(q.netlist.c[dd].a, sizeof q.netlist.c[dd].a, "P1");
  snprintf(q.netlist.c[dd].b, sizeof q.netlist.c[dd].b, "P2");
  assert_int_equal(pneu_params_validate(&q, &err), PNEU_OK);
  pneu_circuit_init(&c, &q);
  double y[PNEU_MAX_STATES], r[2];
  pneu_circuit_initial(&c, y);
  y[pneu_circuit_pressure_state(&c, "P1")] = 5e5;
  y[pneu_circuit_pressure_state(&c, "P2")] = 2e5;
  y[pneu_circuit_pressure_state(&c, "P3")] = 3.3e5;
  y[pneu_circuit_pressure_state(&c, "P4")] = 1.1e5;
  pneu_circuit_dd(&c, y, r);
  assert_true(r[0] == 3e5);
  assert_true(r[1] == 2e5 - c.p_amb);
}

/* The jet sensor's lines are the chambers the ports of the spool faces on them name (netbuild.c,
 * roles by port): the article's circuit-level netlist (Р2's drain device on its ports a P3,
 * b P4, the ДД too) with line 1 renamed L1 and given another volume law of the same volume
 * (valve.exhaust_volume = the line's l·π·d1²/4) is the same drive to the last bit in every
 * standard column (L1, on R2's port a, fills p3_Pa and takes the initial p_sensor); without
 * R2's port no chamber is line 1, a located error naming the old volume key. */
static void jet_sensor_lines_by_port(void **state) {
  (void)state;
  pneu_params p, q;
  load_example(&p, "paper_circuit.json");
  p.netlist.n = 0;
  q = p;
  q.valve.exhaust_volume = p.sensor.line_length * PNEU_PI * p.sensor.line_d1 * p.sensor.line_d1 / 4;
  pneu_netlist_reference(PNEU_LEVEL_CIRCUIT, &q.netlist);
  pneu_netlist_def *d = &q.netlist;
  for (int i = 0; i < d->n; ++i) {
    pneu_component_def *c = &d->c[i];
    if (strcmp(c->name, "P3") == 0) {
      snprintf(c->name, sizeof c->name, "L1");
      snprintf(c->volume, sizeof c->volume, "valve.exhaust_volume");
    }
    if (strcmp(c->a, "P3") == 0) snprintf(c->a, sizeof c->a, "L1");
    if (strcmp(c->b, "P3") == 0) snprintf(c->b, sizeof c->b, "L1");
  }
  const int r2 = pneu_net_def_find(d, "R2");
  assert_true(r2 >= 0);
  assert_string_equal(d->c[r2].a, "L1");
  pneu_error err;
  if (pneu_params_validate(&q, &err) != PNEU_OK) fail_msg("%s", err.message);
  static pneu_circuit c;
  pneu_circuit_init(&c, &q);
  assert_int_equal(c.role_ip[PNEU_ROLE_SENSOR1], pneu_circuit_pressure_state(&c, "L1"));
  assert_string_equal(c.state_name[c.role_ip[PNEU_ROLE_SENSOR1]], "p3");
  same_trace(&p, &q);
  d->c[r2].a[0] = '\0'; /* the old form: line 1 by its volume key, which no chamber has */
  assert_int_equal(pneu_params_validate(&q, &err), PNEU_ECONSIST);
  assert_non_null(strstr(err.message, "sensor.line1"));
}

static void renamed_proportional(void **state) {
  (void)state;
  renamed("afe.json", PNEU_LEVEL_PROGRAM, 1);
}

/* Port `port` of description component i, -1 if none. */
static int port_index(const pneu_netlist *nl, int i, const char *port) {
  for (int k = 0; k < pneu_netlist_port_count(nl, i); ++k) {
    pneu_netlist_port pt;
    assert_int_equal(pneu_netlist_get_port(nl, i, k, &pt), PNEU_OK);
    if (strcmp(pt.name, port) == 0) return k;
  }
  return -1;
}

static int linked(const pneu_netlist *nl, int a, const char *pa, int b, const char *pb) {
  const int ka = port_index(nl, a, pa), kb = port_index(nl, b, pb);
  for (int k = 0; ka >= 0 && kb >= 0 && k < pneu_netlist_link_count(nl); ++k) {
    pneu_netlist_link l;
    assert_int_equal(pneu_netlist_get_link(nl, k, &l), PNEU_OK);
    if ((l.a == a && l.a_port == ka && l.b == b && l.b_port == kb) ||
        (l.b == a && l.b_port == ka && l.a == b && l.a_port == kb))
      return 1;
  }
  return 0;
}

static void describe_level(int level) {
  pneu_params p, q, old;
  load_example(&p, "paper.json");
  p.control.level = level;
  p.netlist.n = 0;
  variants(&p, 0, &q, &old);
  pneu_netlist *nl = NULL;
  pneu_error err;
  assert_int_equal(pneu_netlist_create(&nl, &q, &err), PNEU_OK);
  assert_int_equal(pneu_netlist_find(nl, "R2"), -1);
  int found = 0;
  for (int s = 0;; ++s) { /* every port of every part type, on the part of that type */
    pneu_netlist_source src;
    if (!pneu_netlist_source_info(s, &src)) break;
    assert_non_null(src.port);
    assert_non_null(src.label);
    int comp = -1;
    for (int i = 0; i < pneu_netlist_count(nl); ++i)
      if (strcmp(pneu_netlist_type(nl, i), src.type) == 0) comp = i;
    if (comp < 0) { /* the proportional Р2: not in an abcde netlist; a part of no article's
                       netlist (the directional valves) */
      if (src.article[0]) assert_string_equal(src.type, "prop_valve");
      continue;
    }
    ++found;
    char want[16];
    snprintf(want, sizeof want, "%s", src.article);
    rename_part(want, sizeof want);
    assert_string_equal(pneu_netlist_name(nl, comp), want);
    assert_string_equal(pneu_netlist_label(nl, comp), src.part);
    assert_true(port_index(nl, comp, src.port) >= 0);
  }
  assert_int_equal(found, 11); /* R1 2, R2 3, R3 2, SA 2, PLC 2 */
  /* each restriction's "open" joined to the port its source names */
  const int supply = pneu_netlist_find(nl, "supply"), v2 = pneu_netlist_find(nl, "V2");
  const int nozzle1 = pneu_netlist_find(nl, "nozzle1"), jet = pneu_netlist_find(nl, "jet");
  const int fill = pneu_netlist_find(nl, "brake_fill"), v3 = pneu_netlist_find(nl, "V3");
  assert_true(linked(nl, supply, "open", v2, "supply"));
  assert_true(linked(nl, nozzle1, "open", jet, "nozzle1"));
  assert_true(linked(nl, fill, "open", v3, "fill"));
  assert_false(linked(nl, supply, "open", v3, "fill"));
  assert_string_equal(pneu_netlist_label(nl, supply), "Р2 port: supply -> chamber 1, f1 (eq. 12)");
  if (level == PNEU_LEVEL_CIRCUIT) { /* spool i moves the distributor its type names */
    assert_true(linked(nl, pneu_netlist_find(nl, "V2.spool"), "x", v2, "spool"));
    assert_true(linked(nl, pneu_netlist_find(nl, "V3.spool"), "x", v3, "spool"));
    assert_true(linked(nl, pneu_netlist_find(nl, "pilot_fill"), "open",
                       pneu_netlist_find(nl, "cpu"), "pilot"));
  } else { /* the PLC commands each distributor */
    assert_true(linked(nl, pneu_netlist_find(nl, "cpu"), "out", v2, "command"));
  }
  pneu_netlist_destroy(nl);
}

static void described(void **state) {
  (void)state;
  describe_level(PNEU_LEVEL_PROGRAM);
  describe_level(PNEU_LEVEL_CIRCUIT);
}

/* The stepper (pneudrive/step.h) names a command after the part that sets it. */
static void commands_named_by_part(void **state) {
  (void)state;
  pneu_params p, q, old;
  load_example(&p, "paper.json");
  p.netlist.n = 0;
  variants(&p, 0, &q, &old);
  pneu_stepper *sp = NULL;
  pneu_error err;
  assert_int_equal(pneu_stepper_create(&sp, &q, &err), PNEU_OK);
  assert_true(pneu_stepper_find_command(sp, "V2.supply") >= 0);
  assert_true(pneu_stepper_find_command(sp, "V1.sensor") >= 0);
  assert_true(pneu_stepper_find_command(sp, "cpu.feed2") >= 0); /* f5: the PLC's own */
  assert_true(pneu_stepper_find_command(sp, "R2.supply") < 0);
  pneu_stepper_destroy(sp);
}

/* 1 if s names an article's part: R1-R3, PLC, Р1-Р3 (Cyrillic Р). */
static int names_article(const char *s) {
  static const char *const names[] = {"R1", "R2", "R3", "PLC", "Р1", "Р2", "Р3"};
  for (size_t k = 0; k < sizeof names / sizeof names[0]; ++k)
    if (strstr(s, names[k])) return 1;
  return 0;
}

static void model_labels(const pneu_params *q, const char *const *want, int nwant) {
  pneu_model *m = NULL;
  pneu_error err;
  assert_int_equal(pneu_model_create(&m, q, &err), PNEU_OK);
  int found = 0;
  for (int i = 0; i < pneu_model_indicator_count(m); ++i) {
    const char *name = pneu_model_indicator_name(m, i);
    if (names_article(name)) fail_msg("indicator %d: \"%s\"", i, name);
    for (int k = 0; k < nwant; ++k) found += strcmp(name, want[k]) == 0;
  }
  assert_int_equal(found, nwant);
  pneu_model_destroy(m);
}

static void labels_named_by_part(void **state) {
  (void)state;
  pneu_params p, q, old;
  load_example(&p, "paper_circuit.json");
  p.netlist.n = 0;
  variants(&p, 0, &q, &old);
  static const char *const circuit[] = {"cpu B (slow down)", "cpu D (brake)",
                                        "V3.spool: stick/slip or stop 0",
                                        "V2.drain_spool: stick/slip or stop 1",
                                        "brake engagement: P5 - p_a - p_engage"};
  model_labels(&q, circuit, 5);
  pneu_stepper *sp = NULL;
  pneu_error err;
  assert_int_equal(pneu_stepper_create(&sp, &q, &err), PNEU_OK);
  int energised = 0;
  for (int i = 0; i < pneu_stepper_command_count(sp); ++i) {
    pneu_step_command_info ci;
    assert_int_equal(pneu_stepper_command_info(sp, i, &ci), PNEU_OK);
    if (names_article(ci.label)) fail_msg("command %s: \"%s\"", ci.name, ci.label);
    energised += strncmp(ci.label, "V2 energised: ", 14) == 0 ||
                 strncmp(ci.label, "V1 energised: ", 14) == 0;
  }
  assert_int_equal(energised, 2);
  pneu_stepper_destroy(sp);
  load_example(&p, "afe.json");
  p.netlist.n = 0;
  variants(&p, 1, &q, &old);
  static const char *const prop[] = {"proportional V2: end of the ramp", "cpu C (supply and "
                                     "drain closed)"};
  model_labels(&q, prop, 2);
}

/* A part type whose port follows a spool it does not declare is refused at registration. */
static void spool_port_without_spool(void **state) {
  (void)state;
  static const pneu_part_port ports[] = {
      {"x", {{PNEU_PF_ONE, 0, 0, PNEU_VIA_SELF}}, {{PNEU_PF_SPOOL, 0, 0, PNEU_VIA_SELF}}, 0, "x"}};
  static const size_t nports = 1;
  static const pneu_part_desc desc = {.role = PNEU_PART_DISTRIBUTOR, .label = "no spool",
                                      .levels = PNEU_PART_CIRCUIT, .what = "no spool",
                                      .needs = "", .ports = ports, .nports = &nports};
  static const pneu_comp_type t = {.name = "spoolless_valve", .kind = PNEU_COMP_PART,
                                   .part = &desc};
  assert_int_equal(pneu_comp_type_register(&t), PNEU_EINVAL);
  assert_null(pneu_comp_type_find("spoolless_valve"));
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(renamed_program), cmocka_unit_test(renamed_circuit),
      cmocka_unit_test(renamed_proportional), cmocka_unit_test(described),
      cmocka_unit_test(spool_face_from_port), cmocka_unit_test(second_distributor),
      cmocka_unit_test(labels_named_by_part), cmocka_unit_test(spool_port_without_spool),
      cmocka_unit_test(commands_named_by_part), cmocka_unit_test(pressure_sensor_by_ports),
      cmocka_unit_test(jet_sensor_lines_by_port)};
  return cmocka_run_group_tests(tests, NULL, NULL);
}
