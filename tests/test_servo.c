/*
 * Servo positioning (control.strategy servo: src/control/servo.c, sampled in
 * src/circuit/propvalve.c):
 *   - the law: u = sat(kp·e - kv·v - kf·F + fc·sign(e)) with fc only outside the band, the brake
 *     decision only inside the band and below the speed (exact values);
 *   - on the reference drive (examples/afe.json, X = 363 mm, ΔL = ±0.5 mm) with the default
 *     gains the closed loop settles: positioned (at rest, braked, spool commanded to its centre,
 *     within ±ΔL over the 0.5 s dwell and over 3 s), its brake commanded only inside the
 *     controller's band;
 *   - with noise 0 and delay 0 two runs give the same trace bit for bit; with noise, the same
 *     seed gives the same stop again (1e-15) and another seed another stop;
 *   - the delay: the carriage starts moving one delay later (the first commands are queued).
 */
#include "pneudrive/pneudrive.h"
#include "test_util.h"

#include "control/servo.h"

static void law(void **state) {
  (void)state;
  const pneu_servo_params sp = {.kp = 100, .kv = 3, .kf = 1e-3, .fc = 0.1, .period = 1e-3,
                                .band = 3e-4, .speed = 0.02};
  int b;
  assert_close(pneu_servo_law(&sp, 0.002, 0.01, 50, &b), 0.2 - 0.03 - 0.05 + 0.1, 1e-15);
  assert_int_equal(b, 0);
  assert_close(pneu_servo_law(&sp, -0.002, 0.0, 0, &b), -0.3, 1e-15);
  assert_close(pneu_servo_law(&sp, 0.1, 0.0, 0, &b), 1.0, 0);
  assert_close(pneu_servo_law(&sp, -0.1, 0.0, 0, &b), -1.0, 0);
  assert_close(pneu_servo_law(&sp, 2e-4, 0.01, 0, &b), 0.02 - 0.03, 1e-15); /* no fc inside */
  assert_int_equal(b, 1);
  (void)pneu_servo_law(&sp, 2e-4, 0.03, 0, &b);
  assert_int_equal(b, 0);
}

static pneu_params servo(void) {
  pneu_params p;
  load_example(&p, "afe.json");
  p.control.strategy = PNEU_STRATEGY_SERVO;
  return p;
}

static void settles(void **state) {
  (void)state;
  for (int dw = 0; dw < 2; ++dw) {
    pneu_params p = servo();
    if (dw) p.control.dwell = 3.0;
    pneu_trace tr;
    pneu_result r;
    run_cycle(&p, &tr, &r);
    assert_true(r.stopped && r.positioned && r.valves_final);
    assert_true(fabs(r.error_held) <= p.control.accuracy);
    /* D came from the controller inside its band */
    int found = 0;
    for (size_t i = 0; i < tr.nevents; ++i)
      if (strstr(tr.events[i].what, "D: servo")) {
        found = 1;
        assert_true(fabs(tr.events[i].x - p.control.x_target) <= p.control.servo.band + 1e-12);
      }
    assert_true(found);
    pneu_trace_free(&tr);
  }
}

static void reproducible(void **state) {
  (void)state;
  pneu_params p = servo();
  pneu_trace a, b;
  pneu_result ra, rb;
  run_cycle(&p, &a, &ra);
  run_cycle(&p, &b, &rb);
  assert_int_equal(a.rows, b.rows);
  assert_int_equal(a.nevents, b.nevents);
  for (size_t i = 0; i < a.rows; ++i)
    assert_memory_equal(pneu_trace_row(&a, i), pneu_trace_row(&b, i),
                        (size_t)pneu_trace_ncols(&a) * sizeof(double));
  pneu_trace_free(&a);
  pneu_trace_free(&b);
  /* with noise: the same seed, the same stop; another seed, another */
  p.control.fb.noise_x = 2e-5;
  p.control.fb.noise_v = 2e-3;
  run_cycle(&p, &a, &ra);
  run_cycle(&p, &b, &rb);
  pneu_trace_free(&a);
  pneu_trace_free(&b);
  assert_close(ra.t_stop, rb.t_stop, 1e-15);
  assert_close(ra.x_stop, rb.x_stop, 1e-15);
  p.control.fb.seed = 2;
  run_cycle(&p, &b, &rb);
  pneu_trace_free(&b);
  assert_true(ra.x_stop != rb.x_stop);
}

/* The time x first exceeds 1 mm. */
static double t_moved(const pneu_params *p) {
  pneu_trace tr;
  pneu_result r;
  run_cycle(p, &tr, &r);
  double t = NAN;
  for (size_t i = 0; i < tr.rows && isnan(t); ++i) {
    const double *row = pneu_trace_row(&tr, i);
    if (row[PNEU_COL_X] > 1e-3) t = row[PNEU_COL_TIME];
  }
  pneu_trace_free(&tr);
  return t;
}

static void delayed(void **state) {
  (void)state;
  pneu_params p = servo();
  p.sim.dt_out = 1e-4;
  const double t0 = t_moved(&p);
  p.control.fb.delay = 0.005;
  const double t5 = t_moved(&p);
  assert_close(t5 - t0, 0.005, 2e-4); /* the output interval and the sample */
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(law),
      cmocka_unit_test(settles),
      cmocka_unit_test(reproducible),
      cmocka_unit_test(delayed),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
