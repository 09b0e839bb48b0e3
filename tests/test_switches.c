/*
 * The switching sensors (src/circuit/sensors.c) on tests/data/switches.json: the drive of
 * examples/paper_mufflers.json whose supply follows SEQ.Y1; SEQ supplies chamber 1 until the
 * limit switch LS1 (the carriage at x_s = 150 mm, hysteresis 1 mm) is on, then shuts it; the
 * pressure switch PS1 on chamber 1 goes on at p_on = 3 bar, off at p_off = 2 bar. Facts:
 *   - both thresholds of the hysteresis are located: PS1 on where p1 = 3 bar and off where
 *     p1 = 2 bar (the trace's event rows, within 1 Pa), both solvers; its column sig_PS1_out
 *     is 0 before, 1 between, 0 after;
 *   - LS1 on where x = 150 mm (the event's x within 1e-7 m), and the step program's transition
 *     on LS1.out at the same instant (1e-12 s);
 *   - the limit switch's hysteresis, through the circuit's settle: on at x_s, still on 0.5 mm
 *     back, off 1.1 mm back; side below mirrors it; a pressure switch with p_off > p_on and a
 *     switch on a port that is no chamber/body are located errors (bad_inputs.tsv).
 */
#include "pneudrive/pneudrive.h"
#include "test_util.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "circuit/circuit.h"
#include "circuit/signals.h"

static void load(pneu_params *p) { load_test_data(p, "switches.json"); }

/* The value of column c in the trace's row at time t (an event row), NaN if none. */
static double at_time(const pneu_trace *tr, int c, double t) {
  const int n = pneu_trace_ncols(tr);
  for (size_t i = 0; i < tr->rows; ++i)
    if (tr->data[i * (size_t)n] == t) return tr->data[i * (size_t)n + (size_t)c];
  return NAN;
}

static void thresholds_located(void **state) {
  (void)state;
  pneu_params p;
  load(&p);
  for (int solver = 0; solver < 2; ++solver) {
    p.sim.solver = solver;
    pneu_trace tr;
    pneu_result r;
    run_cycle(&p, &tr, &r);
    const int k = PNEU_EVENT_SIGNAL;
    const pneu_event *on = find_event_of(&tr, k, "PS1.out = 1");
    const pneu_event *off = find_event_of(&tr, k, "PS1.out = 0");
    const pneu_event *ls = find_event_of(&tr, k, "LS1.out = 1");
    const pneu_event *sq = find_event_of(&tr, k, "SEQ: S0 -> S1");
    assert_non_null(on);
    assert_non_null(off);
    assert_non_null(ls);
    assert_non_null(sq);
    const int c1 = pneu_trace_column_find(&tr, "p1_Pa");
    const double p_on = at_time(&tr, c1, on->t), p_off = at_time(&tr, c1, off->t);
    print_message("%s: PS1 on at t = %.9g s, p1 = %.9g Pa; off at t = %.9g s, p1 = %.9g Pa; "
                  "LS1 on at t = %.9g s, x = %.12g m; SEQ at %.9g s\n",
                  solver ? "rk45" : "bdf", on->t, p_on, off->t, p_off, ls->t, ls->x, sq->t);
    assert_true(fabs(p_on - 3e5) <= 1.0 && fabs(p_off - 2e5) <= 1.0);
    assert_true(on->t < ls->t && ls->t < off->t);
    assert_true(fabs(ls->x - 0.15) <= 1e-7);
    assert_true(fabs(sq->t - ls->t) <= 1e-12);
    const int cs = pneu_trace_column_find(&tr, "sig_PS1_out"), n = pneu_trace_ncols(&tr);
    assert_true(cs >= 0);
    for (size_t i = 0; i < tr.rows; ++i) {
      const double t = tr.data[i * (size_t)n], s = tr.data[i * (size_t)n + (size_t)cs];
      if (t < on->t || t > off->t) assert_true(s == 0.0);
      if (t > on->t && t < off->t) assert_true(s == 1.0);
    }
    pneu_trace_free(&tr);
  }
}

/* LS1's value after settling with the carriage at x. */
static double limit_at(pneu_circuit *c, double *y, double x) {
  pneu_event ev[PNEU_MAX_EVENTS_PER_STEP];
  y[c->L.x] = x;
  (void)pneu_circuit_settle(c, 0.1, y, ev, 0);
  return pneu_signal_value(c, pneu_signal_find(&c->sig, "LS1.out"));
}

static void limit_hysteresis(void **state) {
  (void)state;
  pneu_params p;
  load(&p);
  for (int side = 0; side < 2; ++side) {
    for (int i = 0; i < p.netlist.n; ++i)
      if (strcmp(p.netlist.c[i].name, "LS1") == 0) {
        double *own = (double *)(void *)&p.netlist.c[i].own_params;
        own[0] = 0.15;                    /* x */
        own[1] = 1e-3;                    /* hyst */
        *(int *)(void *)&own[2] = side;   /* side */
      }
    pneu_circuit *c = malloc(sizeof *c);
    assert_non_null(c);
    pneu_circuit_init(c, &p);
    double y[PNEU_MAX_STATES];
    pneu_circuit_initial(c, y);
    const double s = side ? -1.0 : 1.0, x0 = side ? 0.2 : 0.1;
    assert_true(limit_at(c, y, x0) == 0.0);
    assert_true(limit_at(c, y, 0.15 + s * 1e-9) == 1.0);
    assert_true(limit_at(c, y, 0.15 - s * 0.5e-3) == 1.0);
    assert_true(limit_at(c, y, 0.15 - s * 1.1e-3) == 0.0);
    assert_true(limit_at(c, y, 0.15 - s * 0.5e-3) == 0.0);
    free(c);
  }
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(thresholds_located),
      cmocka_unit_test(limit_hysteresis),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
