/*
 * The public netlist description (pneudrive/netlist.h) of both reference examples: it lists
 * the components the engine integrates and how they are joined. Facts checked (exact unless
 * stated): every restriction joins exactly two gas ports, both on a chamber or a reservoir,
 * and its opening is set by some component; the chamber count is the number of pressure
 * states of the level; the jet sensor line volume is L_тр·π·d²/4 (relative 1e-12); names are
 * unique; out-of-range queries are refused.
 */
#include "pneudrive/pneudrive.h"
#include "test_util.h"

#include "circuit/circuit.h"
#include "circuit/netlist.h"

#include <string.h>

static int links_of(const pneu_netlist *nl, int i, const char *port_name, int *peer) {
  int n = 0;
  for (int k = 0; k < pneu_netlist_link_count(nl); ++k) {
    pneu_netlist_link l;
    assert_int_equal(pneu_netlist_get_link(nl, k, &l), PNEU_OK);
    pneu_netlist_port pt;
    if (l.a == i) {
      assert_int_equal(pneu_netlist_get_port(nl, i, l.a_port, &pt), PNEU_OK);
      if (strcmp(pt.name, port_name) == 0) {
        if (peer) *peer = l.b;
        ++n;
      }
    }
    if (l.b == i) {
      assert_int_equal(pneu_netlist_get_port(nl, i, l.b_port, &pt), PNEU_OK);
      if (strcmp(pt.name, port_name) == 0) {
        if (peer) *peer = l.a;
        ++n;
      }
    }
  }
  return n;
}

static void check(const char *example, int chambers) {
  pneu_params p;
  load_example(&p, example);
  pneu_netlist *nl = NULL;
  pneu_error err;
  assert_int_equal(pneu_netlist_create(&nl, &p, &err), PNEU_OK);
  const int n = pneu_netlist_count(nl);
  int nch = 0, nres = 0, nrestr = 0;
  for (int i = 0; i < n; ++i) {
    const char *type = pneu_netlist_type(nl, i);
    assert_non_null(type);
    assert_int_equal(pneu_netlist_find(nl, pneu_netlist_name(nl, i)), i); /* unique names */
    if (strcmp(type, "chamber") == 0) ++nch;
    if (strcmp(type, "reservoir") == 0) ++nres;
    if (strcmp(type, "restriction") == 0) {
      ++nrestr;
      int pa = -1, pb = -1;
      assert_int_equal(links_of(nl, i, "a", &pa), 1);
      assert_int_equal(links_of(nl, i, "b", &pb), 1);
      assert_true(pa != pb);
      for (int k = 0; k < 2; ++k) {
        const char *t = pneu_netlist_type(nl, k ? pb : pa);
        assert_true(strcmp(t, "chamber") == 0 || strcmp(t, "reservoir") == 0);
      }
      assert_true(links_of(nl, i, "open", NULL) >= 1);
    }
  }
  assert_int_equal(nch, chambers);
  assert_int_equal(nres, 2);
  assert_true(nrestr >= 9);
  const int p3 = pneu_netlist_find(nl, "P3");
  assert_true(p3 >= 0);
  pneu_netlist_value v;
  assert_int_equal(pneu_netlist_get_value(nl, p3, 0, &v), PNEU_OK);
  assert_string_equal(v.key, "volume");
  assert_string_equal(v.unit, "m^3");
  const double W3 = p.sensor.line_length * 3.14159265358979323846 * p.sensor.line_d1 * p.sensor.line_d1 / 4;
  assert_rel(v.value, W3, 1e-12);
  assert_int_equal(pneu_netlist_get_value(nl, p3, 99, &v), PNEU_EINVAL);
  assert_null(pneu_netlist_type(nl, n));
  assert_int_equal(pneu_netlist_find(nl, "no such component"), -1);
  pneu_netlist_destroy(nl);
}

static void program(void **state) {
  (void)state;
  check("paper.json", 5);
}

static void circuit(void **state) {
  (void)state;
  check("paper_circuit.json", 6);
}

/* A netlist of many parts (the 3 m drive: two lines of 4 and 16 segments) is described whole:
 * the carriage, the brake and the PLC after its 20 chambers and 29 edges, every chamber the
 * carriage moves joined to it by its wall (the description used to stop at 48 components,
 * before the carriage). Every component has its type's look (the type registry), a line's
 * faces too (they were drawn as a component of an unknown type). */
static void long_netlist(void **state) {
  (void)state;
  pneu_params p;
  load_example(&p, "long_stroke.json");
  pneu_netlist *nl = NULL;
  pneu_error err;
  assert_int_equal(pneu_netlist_create(&nl, &p, &err), PNEU_OK);
  const int carriage = pneu_netlist_find(nl, "carriage");
  assert_true(carriage >= 0);
  assert_true(pneu_netlist_find(nl, "brake") >= 0);
  assert_true(pneu_netlist_find(nl, "PLC") >= 0);
  int walls = 0, faces = 0;
  for (int i = 0; i < pneu_netlist_count(nl); ++i) {
    const pneu_netlist_look *lk = pneu_netlist_get_look(nl, i);
    assert_non_null(lk);
    assert_true(lk->shape[0] && lk->legend[0] && lk->glyph[0]);
    if (strcmp(pneu_netlist_type(nl, i), "line") == 0) ++faces;
    int peer = -1;
    if (links_of(nl, i, "wall", &peer) == 1 && peer == carriage) {
      ++walls;
      assert_string_equal(lk->legend, "cylinder chamber (moving wall)");
    }
  }
  assert_int_equal(walls, 2); /* P1 and P2 */
  assert_int_equal(faces, 4 + 16); /* a face per segment, the far end's at b (docs/lines.md) */
  assert_null(pneu_netlist_get_look(nl, pneu_netlist_count(nl)));
  pneu_netlist_destroy(nl);
}

/* Roles, not names: the reference netlist of each level with every chamber renamed (P1 left,
 * P2 right, P3 jet1, P4 jet2, P5 channel, Py pilot) is the same drive. The carriage, brake, jet
 * sensor, ДД, spools and PLC find their chambers by what they are (their volume laws), so the
 * cycle is the same to the last bit: the same rows, every standard column equal, no column of
 * its own for a renamed chamber (it feeds the standard one), the same events; and the same
 * states under the same names (a role's chamber's pressure is p1 ... p5, py: the FMI
 * variables do not follow the chambers' names). */
static void rename_port(char *s, size_t n) {
  static const char *from[] = {"P1", "P2", "P3", "P4", "P5", "Py"};
  static const char *to[] = {"left", "right", "jet1", "jet2", "channel", "pilot"};
  for (size_t k = 0; k < sizeof from / sizeof from[0]; ++k)
    if (strcmp(s, from[k]) == 0) {
      snprintf(s, n, "%s", to[k]);
      return;
    }
}

static void renamed(const char *example, int level) {
  pneu_params p, q;
  load_example(&p, example);
  q = p;
  pneu_netlist_reference(level, &q.netlist);
  for (int i = 0; i < q.netlist.n; ++i) {
    pneu_component_def *c = &q.netlist.c[i];
    rename_port(c->name, sizeof c->name);
    rename_port(c->a, sizeof c->a);
    rename_port(c->b, sizeof c->b);
  }
  pneu_error err;
  assert_int_equal(pneu_params_validate(&q, &err), PNEU_OK);
  static pneu_circuit ca, cb;
  pneu_circuit_init(&ca, &p);
  pneu_circuit_init(&cb, &q);
  assert_int_equal(ca.L.n, cb.L.n);
  for (int i = 0; i < ca.L.n; ++i) assert_string_equal(ca.state_name[i], cb.state_name[i]);
  assert_int_equal(pneu_circuit_pressure_state(&cb, "left"), ca.role_ip[PNEU_ROLE_SIDE1]);
  assert_string_equal(cb.state_name[cb.role_ip[PNEU_ROLE_SIDE1]], "p1");
  pneu_trace a, b;
  pneu_result ra, rb;
  run_cycle(&p, &a, &ra);
  run_cycle(&q, &b, &rb);
  assert_int_equal(pneu_trace_ncols(&b), PNEU_COL_COUNT);
  assert_int_equal(a.rows, b.rows);
  assert_true(a.rows > 100);
  for (size_t k = 0; k < a.rows * PNEU_COL_COUNT; ++k) assert_true(a.data[k] == b.data[k]);
  assert_int_equal(a.nevents, b.nevents);
  for (size_t k = 0; k < a.nevents; ++k) assert_true(a.events[k].t == b.events[k].t);
  assert_true(ra.stopped && rb.stopped);
  pneu_trace_free(&a);
  pneu_trace_free(&b);
  pneu_netlist *nl = NULL; /* the description labels a chamber by its role */
  assert_int_equal(pneu_netlist_create(&nl, &q, &err), PNEU_OK);
  assert_string_equal(pneu_netlist_label(nl, pneu_netlist_find(nl, "left")),
                      "ПЦ1 chamber 1, P1 (eq. 12)");
  assert_string_equal(pneu_netlist_label(nl, pneu_netlist_find(nl, "jet2")),
                      "СА nozzle line 2, P4 (eq. 15)");
  pneu_netlist_destroy(nl);
}

static void roles(void **state) {
  (void)state;
  renamed("paper.json", PNEU_LEVEL_PROGRAM);
  renamed("paper_circuit.json", PNEU_LEVEL_CIRCUIT);
}

int main(void) {
  const struct CMUnitTest tests[] = {cmocka_unit_test(program), cmocka_unit_test(circuit),
                                     cmocka_unit_test(long_netlist), cmocka_unit_test(roles)};
  return cmocka_run_group_tests(tests, NULL, NULL);
}
