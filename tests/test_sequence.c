/*
 * The step controller (src/circuit/seqpart.c, src/control/sequence.c, src/io/config_sequence.c)
 * the way a user writes it: tests/data/sequence.json, the drive of examples/paper_mufflers.json
 * whose supply restriction follows the output Y1 of a program SEQ:
 *     S0 --after 20 ms--> S1 (Y1 = 1) --carriage.x >= 150 mm--> S2 (final)
 * Facts, both solvers:
 *   - the timer step lasts its time: the event "SEQ: S0 -> S1" at t = 20 ms within 1e-9 s, and
 *     chamber 1 is not fed before it (within 1e-3 Pa of p_a);
 *   - the position transition fires where the carriage reaches 150 mm: the event's x within
 *     1e-7 m of 0.15 m (the root finder locates t; x = x_s at the located time within its
 *     tolerance), and Y1 = 0 after it: chamber 1 is fed no more, so the carriage, coasting
 *     and braked by friction, never reaches the article's close point;
 *   - the program written out with the parameters (pneu_params_write_json: `pneudrive params
 *     --write`, convert) loads to the same program and the same trace bit for bit.
 * Bad programs are bad_inputs.tsv's seq_* cases.
 */
#include "pneudrive/pneudrive.h"
#include "test_util.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static void load(pneu_params *p) { load_test_data(p, "sequence.json"); }

static void program_runs(void **state) {
  (void)state;
  pneu_params p;
  load(&p);
  for (int solver = 0; solver < 2; ++solver) {
    p.sim.solver = solver;
    pneu_trace tr;
    pneu_result r;
    run_cycle(&p, &tr, &r);
    const int k = PNEU_EVENT_SIGNAL;
    const pneu_event *e1 = find_event_of(&tr, k, "SEQ: S0 -> S1 (after 0.02 s)");
    const pneu_event *e2 = find_event_of(&tr, k, "SEQ: S1 -> S2 (carriage.x >= 150 mm)");
    assert_non_null(e1);
    assert_non_null(e2);
    print_message("%s: S0 -> S1 at t = %.15g s; S1 -> S2 at t = %.9g s, x = %.12g m\n",
                  solver ? "rk45" : "bdf", e1->t, e2->t, e2->x);
    assert_true(fabs(e1->t - 0.02) <= 1e-9);
    assert_true(fabs(e2->x - 0.15) <= 1e-7);
    const int c1 = pneu_trace_column_find(&tr, "p1_Pa"), ncol = pneu_trace_ncols(&tr);
    double dev = 0, xmax = -1;
    for (size_t i = 0; i < tr.rows; ++i) {
      const double t = tr.data[i * (size_t)ncol];
      if (t < 0.02) dev = fmax(dev, fabs(tr.data[i * (size_t)ncol + (size_t)c1] - p.gas.p_atm));
      xmax = fmax(xmax, tr.data[i * (size_t)ncol + PNEU_COL_X]);
    }
    print_message("before S1 |p1 - p_a| <= %.3g Pa; largest x %.6g m\n", dev, xmax);
    assert_true(dev <= 1e-3);
    assert_true(xmax > 0.15 && xmax < p.control.x_close);
    pneu_trace_free(&tr);
  }
}

static void program_round_trip(void **state) {
  (void)state;
  pneu_params p, q;
  load(&p);
  FILE *f = tmpfile();
  assert_non_null(f);
  pneu_error err;
  if (pneu_params_write_json(&p, f, &err)) fail_msg("%s", err.message);
  const long len = ftell(f);
  assert_true(len > 0);
  rewind(f);
  char *text = calloc((size_t)len + 1, 1);
  assert_non_null(text);
  assert_int_equal(fread(text, 1, (size_t)len, f), (size_t)len);
  fclose(f);
  pneu_params_default(&q);
  if (pneu_params_load_string(&q, text, (size_t)len, "written.json", &err)) fail_msg("%s", err.message);
  free(text);
  assert_int_equal(q.sequence.nsteps, 3);
  assert_int_equal(q.sequence.ntrans, 2);
  pneu_trace a, b;
  pneu_result ra, rb;
  run_cycle(&p, &a, &ra);
  run_cycle(&q, &b, &rb);
  assert_int_equal(a.rows, b.rows);
  for (size_t i = 0; i < a.rows * (size_t)pneu_trace_ncols(&a); ++i)
    assert_true(a.data[i] == b.data[i]);
  pneu_trace_free(&a);
  pneu_trace_free(&b);
}

/* The article's A/B/C/D program as a step program (examples/paper_sequence.json): the PLC's
 * inputs bound to the program's outputs. Every column of examples/paper.json's trace, row for
 * row, within 1e-9 relative (1e-12 absolute), the stop and its judgement alike. */
static void paper_program(void **state) {
  (void)state;
  pneu_params p, q;
  load_example(&p, "paper.json");
  load_example(&q, "paper_sequence.json");
  pneu_trace a, b;
  pneu_result ra, rb;
  run_cycle(&p, &a, &ra);
  run_cycle(&q, &b, &rb);
  print_message("rows %zu and %zu; stop %.15g s and %.15g s, x %.15g m and %.15g m\n", a.rows,
                b.rows, ra.t_stop, rb.t_stop, ra.x_stop, rb.x_stop);
  assert_int_equal(a.rows, b.rows);
  assert_int_equal(ra.stopped, rb.stopped);
  assert_int_equal(ra.valves_final, rb.valves_final);
  assert_int_equal(ra.positioned, rb.positioned);
  const int na = pneu_trace_ncols(&a), nb = pneu_trace_ncols(&b);
  double worst = 0;
  for (int k = 0; k < na; ++k) {
    const pneu_column_info *ci = pneu_trace_column(&a, k);
    const int kb = pneu_trace_column_find(&b, ci->name);
    assert_true(kb >= 0);
    for (size_t i = 0; i < a.rows; ++i) {
      const double x = a.data[i * (size_t)na + (size_t)k], y = b.data[i * (size_t)nb + (size_t)kb];
      const double d = fabs(x - y), tol = 1e-9 * fmax(fabs(x), fabs(y)) + 1e-12;
      worst = fmax(worst, d / tol);
      if (d > tol) fail_msg("%s row %zu: %.17g and %.17g", ci->name, i, x, y);
    }
  }
  print_message("largest difference over the tolerance: %.3g\n", worst);
  assert_true(fabs(ra.t_stop - rb.t_stop) <= 1e-9 && fabs(ra.x_stop - rb.x_stop) <= 1e-9);
  pneu_trace_free(&a);
  pneu_trace_free(&b);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(program_runs),
      cmocka_unit_test(program_round_trip),
      cmocka_unit_test(paper_program),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
