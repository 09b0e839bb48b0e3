/*
 * The cycle time against the on/off valves' switching delay (pneu_optimal_delays,
 * src/fit/optimal_delay.c; docs/optimal.md §2a), on the reference drive at 0 and 10 ms:
 *  - at delay 0 each scheme's time is pneu_optimal's own (the same search; 1e-12 s);
 *  - the trapezoid with a solenoid Р2 cannot start before its supply valve opens, and every
 *    later command can be anticipated by the retuned switching points: T(10 ms) = T(0) + 10 ms
 *    within 1 ms (the tuner's resolution; measured 10.00 ms);
 *  - the AFE's brake is commanded at v = 0 and cannot be anticipated, its stepper-driven Р2
 *    is not delayed: 0 < T(10 ms) - T(0) < 10 ms (measured 6.9 ms);
 *  - the trapezoid with the stepper-driven Р2 has only its brake and sensor valves delayed, and
 *    D can be anticipated: |T(10 ms) - T(0)| <= 1 ms (measured -0.4 ms);
 *  - every point is positioned (feasible), and a delay outside [0, 0.1] s is refused.
 */
#include <math.h>

#include "pneudrive/pneudrive.h"
#include "test_util.h"

static void delays(void **state) {
  (void)state;
  pneu_params p;
  load_example(&p, "afe.json");
  pneu_optimal_options o = pneu_optimal_default_options();
  o.pmp = 0;
  const double d[2] = {0.0, 0.010};
  pneu_delay_point pt[2];
  pneu_error err;
  assert_int_equal(pneu_optimal_delays(&p, &o, d, 2, pt, &err), PNEU_OK);
  for (int k = 0; k < 2; ++k) {
    print_message("delay %.0f ms: ABCDE solenoid %.6f s, stepper %.6f s, AFE %.6f s\n",
                  1e3 * d[k], pt[k].t[PNEU_DELAY_ABCDE], pt[k].t[PNEU_DELAY_ABCDE_STEPPER],
                  pt[k].t[PNEU_DELAY_AFE]);
    for (int s = 0; s < PNEU_DELAY_MULTI; ++s) assert_true(pt[k].feasible[s]);
    assert_false(pt[k].feasible[PNEU_DELAY_MULTI]); /* one switch asked: no multi-switch */
  }
  pneu_optimal_result *r = test_malloc(sizeof *r);
  assert_int_equal(pneu_optimal(&p, &o, r, &err), PNEU_OK);
  assert_close(pt[0].t[PNEU_DELAY_ABCDE], r->abcde.t_stop, 1e-12);
  assert_close(pt[0].t[PNEU_DELAY_AFE], r->afe.t_stop, 1e-12);
  test_free(r);
  const double *t0 = pt[0].t, *t1 = pt[1].t;
  assert_close(t1[PNEU_DELAY_ABCDE] - t0[PNEU_DELAY_ABCDE], 0.010, 1e-3);
  assert_true(t1[PNEU_DELAY_AFE] - t0[PNEU_DELAY_AFE] > 0);
  assert_true(t1[PNEU_DELAY_AFE] - t0[PNEU_DELAY_AFE] < 0.010);
  assert_close(t1[PNEU_DELAY_ABCDE_STEPPER], t0[PNEU_DELAY_ABCDE_STEPPER], 1e-3);
  const double bad = 0.2;
  assert_int_equal(pneu_optimal_delays(&p, &o, &bad, 1, pt, &err), PNEU_ERANGE);
}

int main(void) {
  const struct CMUnitTest tests[] = {cmocka_unit_test(delays)};
  return cmocka_run_group_tests(tests, NULL, NULL);
}
