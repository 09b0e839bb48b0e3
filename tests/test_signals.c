/*
 * Named signals on the circuit (src/circuit/signals.h), on tests/data/signal_step.json: the
 * drive of examples/paper_mufflers.json whose supply restriction follows the signal go.out of
 * a signal_step (0 until t = 50 ms, then 1) instead of Р2's port. Facts:
 *   - the step is event-located: the run's event "go.out = 1" at t = 50 ms within 1e-9 s, both
 *     solvers; before it chamber 1 is not fed (its pressure within 1e-3 Pa of p_a at every
 *     sample before 50 ms; fed, it rises by about 1e7 Pa/s), after it it is (above p_a + 0.1
 *     bar 2 ms later);
 *   - a part's port follows its input (PNEU_PF_SIGNAL) the way a valve of the registry reads a
 *     solenoid: a test-only part type "test_valve" with one input "sol" and one port "open",
 *     registered here, bound by the netlist's "in": {"sol": "go.out"}: the same run, sample for
 *     sample, as the restriction following go.out directly; pneu_signal_input gives the index
 *     of the bound signal, pneu_signal_value its value before and after the step;
 *   - a part whose input is bound to nothing, or to an unknown signal, is a located error;
 *   - a directional valve (dirvalve.c) whose solenoid port names a signal switches its delay
 *     after the signal's located step (valve_follows_signal).
 */
#include "pneudrive/pneudrive.h"
#include "test_util.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "circuit/circuit.h"
#include "circuit/parts.h"
#include "circuit/signals.h"
#include "circuit/types.h"

/* The test part: a 2/2 valve whose port "open" follows its solenoid input "sol". */
static const char *const valve_inputs[] = {"sol", NULL};
static const pneu_signal_ops valve_ops = {.inputs = valve_inputs};
static const pneu_part_port valve_ports[] = {
    {"open", {{PNEU_PF_SIGNAL, 0, 0, PNEU_VIA_SELF}}, {{PNEU_PF_SIGNAL, 0, 0, PNEU_VIA_SELF}}, 0,
     "test valve: open while its solenoid is"}};
static const size_t valve_nports = 1;
static const pneu_part_desc valve_part = {
    PNEU_PART_DISTRIBUTOR, "test 2/2 valve", PNEU_PART_PROGRAM | PNEU_PART_CIRCUIT, 0,
    "test valve (test_valve)", "", NULL, valve_ports, &valve_nports};
static const pneu_comp_type valve_type = {
    .name = "test_valve",
    .kind = PNEU_COMP_PART,
    .look = {"plain", "", "", "", "▯", "test valve", 0},
    .alt = {"", "", "", "", "", "", 0},
    .out_port = "ports",
    .part = &valve_part,
    .signal = &valve_ops};

static char *read_text(const char *name, size_t *len) {
  char path[512];
  snprintf(path, sizeof path, "%s/tests/data/%s", PNEU_SOURCE_DIR, name);
  FILE *f = fopen(path, "rb");
  assert_non_null(f);
  char *buf = calloc(1 << 20, 1);
  assert_non_null(buf);
  *len = fread(buf, 1, (1 << 20) - 1, f);
  fclose(f);
  return buf;
}

/* signal_step.json with text `from` replaced by `to` (once); the loader's status, err. */
static pneu_status load_edited(pneu_params *p, const char *from, const char *to,
                               pneu_error *err) {
  size_t len;
  char *text = read_text("signal_step.json", &len);
  char *at = strstr(text, from);
  assert_non_null(at);
  const size_t nf = strlen(from), nt = strlen(to);
  char *out = calloc(len + nt + 1, 1);
  assert_non_null(out);
  memcpy(out, text, (size_t)(at - text));
  memcpy(out + (at - text), to, nt);
  memcpy(out + (at - text) + nt, at + nf, len - (size_t)(at - text) - nf);
  pneu_params_default(p);
  const pneu_status st = pneu_params_load_string(p, out, strlen(out), "in.json", err);
  free(text);
  free(out);
  return st;
}

#define DIRECT "\"open\": \"go.out\""

static void load_direct(pneu_params *p) {
  pneu_error err;
  if (load_edited(p, DIRECT, DIRECT, &err)) fail_msg("%s", err.message);
}

/* The part version: the supply follows V.open, V's solenoid go.out. */
static pneu_status load_part(pneu_params *p, const char *in, pneu_error *err) {
  char to[256];
  snprintf(to, sizeof to, "\"open\": \"V.open\"}, {\"name\": \"V\", \"type\": \"test_valve\"%s}",
           in);
  return load_edited(p, DIRECT "\n    }", to, err) ? PNEU_ECONSIST : PNEU_OK;
}

static double col(const pneu_trace *tr, size_t row, int c) {
  return tr->data[row * (size_t)pneu_trace_ncols(tr) + (size_t)c];
}

/* The step's event at 50 ms and chamber 1 fed only from then on. */
static void check_step(const pneu_params *p, pneu_trace *tr) {
  pneu_result r;
  run_cycle(p, tr, &r);
  double t_ev = -1;
  for (size_t i = 0; i < tr->nevents; ++i)
    if (tr->events[i].kind == PNEU_EVENT_SIGNAL && strstr(tr->events[i].what, "go.out = 1"))
      t_ev = tr->events[i].t;
  print_message("go.out = 1 at t = %.15g s\n", t_ev);
  assert_true(fabs(t_ev - 0.05) <= 1e-9);
  const int c1 = pneu_trace_column_find(tr, "p1_Pa");
  assert_true(c1 >= 0);
  int before = 0, after = 0;
  double dev = 0;
  for (size_t i = 0; i < tr->rows; ++i) {
    const double t = col(tr, i, PNEU_COL_TIME), p1 = col(tr, i, c1);
    if (t < 0.05) {
      ++before;
      dev = fmax(dev, fabs(p1 - p->gas.p_atm));
    } else if (t >= 0.052 && t < 0.06) {
      ++after;
      assert_true(p1 > p->gas.p_atm + 0.1e5);
    }
  }
  print_message("before the step |p1 - p_a| <= %.3g Pa\n", dev);
  assert_true(dev <= 1e-3); /* fed, chamber 1 rises by about 1e7 Pa/s */
  assert_true(before > 10 && after > 2);
}

static void step_located(void **state) {
  (void)state;
  pneu_params p;
  load_direct(&p);
  for (int solver = 0; solver < 2; ++solver) {
    p.sim.solver = solver;
    pneu_trace tr;
    check_step(&p, &tr);
    pneu_trace_free(&tr);
  }
}

static void part_follows_input(void **state) {
  (void)state;
  pneu_params p, q;
  pneu_error err;
  load_direct(&q);
  if (load_part(&p, ", \"in\": {\"sol\": \"go.out\"}", &err)) fail_msg("%s", err.message);
  pneu_trace a, b;
  check_step(&p, &a);
  pneu_result r;
  run_cycle(&q, &b, &r);
  assert_int_equal(a.rows, b.rows);
  for (size_t i = 0; i < a.rows * (size_t)pneu_trace_ncols(&a); ++i)
    assert_true(a.data[i] == b.data[i]);
  pneu_trace_free(&a);
  pneu_trace_free(&b);
  /* the interface a valve's own code reads */
  pneu_circuit *c = malloc(sizeof *c);
  assert_non_null(c);
  pneu_circuit_init(c, &p);
  double y[PNEU_MAX_STATES];
  pneu_circuit_initial(c, y);
  const int v = pneu_net_def_find(&c->p.netlist, "V");
  const int s = pneu_signal_input(c, v, 0);
  assert_true(s >= 0);
  assert_string_equal(c->sig.name[s], "go.out");
  assert_true(pneu_signal_value(c, s) == 0.0);
  assert_int_equal(pneu_signal_input(c, v, 1), -1);
  double g[PNEU_MAX_ROOTS];
  pneu_circuit_roots(c, 0.06, y, g);
  pneu_event ev[PNEU_MAX_EVENTS_PER_STEP];
  (void)pneu_circuit_settle(c, 0.06, y, ev, 0); /* past the step: it fires */
  assert_true(pneu_signal_value(c, s) == 1.0);
  free(c);
}

static void bad_bindings(void **state) {
  (void)state;
  pneu_params p;
  pneu_error err;
  assert_int_not_equal(load_part(&p, "", &err), PNEU_OK);
  print_message("%s\n", err.message);
  assert_non_null(strstr(err.message, "netlist.V.in: input sol of the test_valve is driven by "
                                      "no signal"));
  assert_int_not_equal(load_part(&p, ", \"in\": {\"sol\": \"go.nothing\"}", &err), PNEU_OK);
  print_message("%s\n", err.message);
  assert_non_null(strstr(err.message, "netlist.V.in.sol: no signal \"go.nothing\" (known: "
                                      "go.out)"));
  assert_int_not_equal(load_part(&p, ", \"in\": {\"coil\": \"go.out\"}", &err), PNEU_OK);
  print_message("%s\n", err.message);
  assert_non_null(strstr(err.message, "a test_valve has no input \"coil\" (known: sol)"));
}

/* A directional valve's solenoid on a named signal (tests/data/dirvalve_signal.json: V1, a 5/2
 * valve with a 4 ms switching delay, its port a on go.out, stepped at 20 ms): the valve is
 * actuated 4 ms after the signal's located step, within 1e-9 s, both solvers. */
static void valve_follows_signal(void **state) {
  (void)state;
  pneu_params p;
  load_test_data(&p, "dirvalve_signal.json");
  for (int solver = 0; solver < 2; ++solver) {
    p.sim.solver = solver;
    pneu_trace tr;
    pneu_result r;
    run_cycle(&p, &tr, &r);
    const pneu_event *go = find_event_of(&tr, PNEU_EVENT_SIGNAL, "go.out = 1");
    const pneu_event *v1 = NULL;
    for (size_t i = 0; i < tr.nevents && !v1; ++i)
      if (strstr(tr.events[i].what, "V1: actuated")) v1 = &tr.events[i];
    assert_non_null(go);
    assert_non_null(v1);
    print_message("%s: go.out = 1 at %.12g s, V1 actuated at %.12g s\n", solver ? "rk45" : "bdf",
                  go->t, v1->t);
    assert_true(fabs(go->t - 0.02) <= 1e-9 && fabs(v1->t - 0.024) <= 1e-9);
    pneu_trace_free(&tr);
  }
}

int main(void) {
  if (pneu_comp_type_register(&valve_type) != PNEU_OK) return 1;
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(step_located),
      cmocka_unit_test(part_follows_input),
      cmocka_unit_test(bad_bindings),
      cmocka_unit_test(valve_follows_signal),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
