/*
 * The fast kernels (src/solve/fast_kernels.c: serial vector, dense matrix and dense LU in place
 * of SUNDIALS' own) give the same reference cycles as SUNDIALS' kernels: both examples, both
 * solvers, at the default tolerance (rtol 1e-6) and at rtol = atol = 1e-10. One binary compares
 * both through the runtime switch pneu_sim_use_fast_kernels (src/solve/sim_internal.h).
 *
 * Tolerances, by what the kernels do:
 *   - RK45 (ARKODE ERK) uses only the vector kernels, which repeat SUNDIALS' serial operations
 *     operation for operation: the cycles must be identical to the last bit (every row, every
 *     event time, the step count).
 *   - BDF (CVODE) also uses the dense LU, whose back substitution multiplies by a stored 1/U_kk
 *     where SUNDIALS divides: the last bit of a Newton correction differs, the step controller
 *     then takes other steps (540 vs 531 at rtol 1e-6), and the cycles differ by the integration
 *     error, not by rounding. So the bound is the integration error itself: in every column, the
 *     largest |fast - SUNDIALS| over the output instants <= 3 times the largest |SUNDIALS(rtol)
 *     - SUNDIALS(rtol/100)| + 1e-9 of the column's range; the same for t_stop and x_stop
 *     (floors 1e-9 s, 1e-9 m); the same events (kind, phase, text) in the same order.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "pneudrive/pneudrive.h"
#include "solve/sim_internal.h"
#include "test_util.h"

static void run(pneu_params p, double rtol, int fast, pneu_trace *tr, pneu_result *r) {
  pneu_error err;
  pneu_sim *s = NULL;
  p.sim.rtol = rtol;
  p.sim.atol = rtol;
  pneu_trace_init(tr);
  if (pneu_sim_create(&s, &p, &err) || pneu_sim_use_fast_kernels(s, fast, &err) ||
      pneu_sim_run(s, tr, r, &err)) {
    pneu_sim_destroy(s);
    print_error("%s\n", err.message);
    fail();
  }
  pneu_sim_destroy(s);
}

static void same_events(const pneu_trace *a, const pneu_trace *b) {
  assert_int_equal(a->nevents, b->nevents);
  for (size_t i = 0; i < a->nevents; ++i) {
    assert_int_equal(a->events[i].kind, b->events[i].kind);
    assert_int_equal(a->events[i].phase, b->events[i].phase);
    assert_string_equal(a->events[i].what, b->events[i].what);
  }
}

/* RK45: bit for bit. */
static void identical(const pneu_params *p, double rtol) {
  pneu_trace a, b;
  pneu_result ra, rb;
  run(*p, rtol, 1, &a, &ra);
  run(*p, rtol, 0, &b, &rb);
  same_events(&a, &b);
  assert_int_equal(a.rows, b.rows);
  assert_int_equal(ra.stats.steps, rb.stats.steps);
  assert_memory_equal(a.data, b.data, a.rows * PNEU_COL_COUNT * sizeof(double));
  for (size_t i = 0; i < a.nevents; ++i) assert_true(a.events[i].t == b.events[i].t);
  print_message("  rk45 rtol %g: %zu rows, %zu events, %ld steps: identical\n", rtol, a.rows,
                a.nevents, ra.stats.steps);
  pneu_trace_free(&a);
  pneu_trace_free(&b);
}

/* BDF: within the integration error. */
static void within_integration_error(const pneu_params *p, double rtol) {
  pneu_trace f, s, t; /* fast, SUNDIALS, SUNDIALS at rtol/100 */
  pneu_result rf, rs, rt;
  run(*p, rtol, 1, &f, &rf);
  run(*p, rtol, 0, &s, &rs);
  run(*p, rtol / 100, 0, &t, &rt);
  assert_true(rf.stopped && rs.stopped && rt.stopped);
  same_events(&f, &s);
  double worst = 0.0; /* max over columns and instants of |fast - S| / bound */
  const double dt = p->sim.dt_out, t_end = fmin(rf.t_end, rs.t_end);
  for (int c = 1; c < PNEU_COL_COUNT; ++c) {
    if (c == PNEU_COL_STAGE || c == PNEU_COL_MODE) continue; /* discrete: the events say it */
    double lo = INFINITY, hi = -INFINITY;
    for (size_t i = 0; i < s.rows; ++i) {
      lo = fmin(lo, pneu_trace_row(&s, i)[c]);
      hi = fmax(hi, pneu_trace_row(&s, i)[c]);
    }
    double dks = 0.0, dst = 0.0; /* max over the output instants of |fast - S|, |S - S/100| */
    for (long k = 0; (double)k * dt <= t_end; ++k) {
      const double tk = (double)k * dt;
      const double vs = pneu_trace_value_at(&s, c, tk);
      dks = fmax(dks, fabs(pneu_trace_value_at(&f, c, tk) - vs));
      dst = fmax(dst, fabs(vs - pneu_trace_value_at(&t, c, tk)));
    }
    const double q = dks / (3.0 * dst + 1e-9 * (hi - lo));
    if (q > 1.0)
      print_error("%s: max |fast - SUNDIALS| %.3g, max integration error %.3g\n",
                  pneu_column_name(c), dks, dst);
    worst = fmax(worst, q);
  }
  print_message("  bdf rtol %g: %zu/%zu rows, steps %ld/%ld; |fast - SUNDIALS| is at most %.2f "
                "of the bound (3 x the integration error); t_stop %.9f/%.9f s\n",
                rtol, f.rows, s.rows, rf.stats.steps, rs.stats.steps, worst, rf.t_stop,
                rs.t_stop);
  assert_true(worst <= 1.0);
  assert_close(rf.t_stop, rs.t_stop, 3.0 * fabs(rs.t_stop - rt.t_stop) + 1e-9);
  assert_close(rf.x_stop, rs.x_stop, 3.0 * fabs(rs.x_stop - rt.x_stop) + 1e-9);
  pneu_trace_free(&f);
  pneu_trace_free(&s);
  pneu_trace_free(&t);
}

static void same_cycles(void **state) {
  (void)state;
  if (!pneu_sim_fast_kernels_built()) {
    print_message("built with PNEU_FAST_KERNELS=OFF: nothing to compare\n");
    skip();
  }
  const char *ex[2] = {"paper.json", "paper_circuit.json"};
  for (int e = 0; e < 2; ++e) {
    pneu_params p;
    load_example(&p, ex[e]);
    print_message("%s\n", ex[e]);
    p.sim.solver = PNEU_SOLVER_RK45;
    identical(&p, 1e-6);
    identical(&p, 1e-10);
    p.sim.solver = PNEU_SOLVER_BDF;
    within_integration_error(&p, 1e-6);
    within_integration_error(&p, 1e-10);
  }
}

/* The switch is real: in a build without the kernels, asking for them is refused. */
static void switch_refused_without_kernels(void **state) {
  (void)state;
  pneu_params p;
  load_example(&p, "paper.json");
  pneu_sim *s = NULL;
  pneu_error err;
  assert_int_equal(pneu_sim_create(&s, &p, &err), PNEU_OK);
  assert_int_equal(pneu_sim_use_fast_kernels(s, 0, &err), PNEU_OK);
  assert_int_equal(pneu_sim_use_fast_kernels(s, 1, &err),
                   pneu_sim_fast_kernels_built() ? PNEU_OK : PNEU_EINVAL);
  pneu_sim_destroy(s);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(same_cycles),
      cmocka_unit_test(switch_refused_without_kernels),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
