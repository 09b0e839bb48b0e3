/*
 * Feedback switching (control.strategy feedback, src/control/plc.c): the PLC commands B when
 * the distance left to the target falls below v_m²/(2 decel) + creep and D when it falls below
 * v_m brake_time, from the measured position and speed, with a seeded noise and a delay.
 *  - the measurement noise has the RMS asked for (within 5 % over 20 s), is the same for one
 *    seed and differs for another, and is absent at zero amplitude;
 *  - the commands are located where their rules hold (to 1 µm, from the event's own x and v);
 *  - a delay puts each command exactly that long after its condition (1e-9 s);
 *  - over the heaviest and the lightest load, the feedback's stop moves less than the fixed
 *    points' (the point of the article's sensor);
 *  - the fixed points x_slow, x_brake play no part in a feedback cycle.
 */
#include "pneudrive/pneudrive.h"
#include "test_util.h"

#include <stdlib.h>
#include <string.h>

#include "control/plc.h"

static void noise_rms(void **state) {
  (void)state;
  pneu_feedback_params fb = {.noise_x = 1e-4, .noise_v = 0.02, .noise_bw = 200, .seed = 7};
  double sx = 0, sv = 0, first = 0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    double xm, vm;
    const double t = 1e-4 * i;
    pneu_plc_measure(&fb, t, 0.3, 0.5, &xm, &vm);
    sx += (xm - 0.3) * (xm - 0.3);
    sv += (vm - 0.5) * (vm - 0.5);
    if (i == 1234) first = xm;
  }
  assert_rel(sqrt(sx / n), 1e-4, 0.05);
  assert_rel(sqrt(sv / n), 0.02, 0.05);
  double xm, vm;
  pneu_plc_measure(&fb, 0.1234, 0.3, 0.5, &xm, &vm);
  assert_close(xm, first, 0.0); /* the same seed: the same noise */
  fb.seed = 8;
  pneu_plc_measure(&fb, 0.1234, 0.3, 0.5, &xm, &vm);
  assert_true(fabs(xm - first) > 1e-9);
  fb.noise_x = fb.noise_v = 0;
  pneu_plc_measure(&fb, 0.1234, 0.3, 0.5, &xm, &vm);
  assert_close(xm, 0.3, 0.0);
  assert_close(vm, 0.5, 0.0);
}

static const pneu_event *find_event(const pneu_trace *tr, const char *prefix) {
  for (size_t i = 0; i < tr->nevents; ++i)
    if (strncmp(tr->events[i].what, prefix, strlen(prefix)) == 0) return &tr->events[i];
  return NULL;
}

static void run(const pneu_params *p, pneu_trace *tr, pneu_result *r) {
  pneu_sim *s;
  pneu_error err;
  if (pneu_sim_create(&s, p, &err) || pneu_sim_run(s, tr, r, &err)) {
    print_error("%s\n", err.message);
    fail();
  }
  pneu_sim_destroy(s);
}

static void rules_located(void **state) {
  (void)state;
  pneu_params p;
  load_example(&p, "paper.json");
  p.control.strategy = PNEU_STRATEGY_FEEDBACK;
  pneu_trace tr;
  pneu_trace_init(&tr);
  pneu_result r;
  run(&p, &tr, &r);
  assert_true(r.stopped);
  const pneu_event *b = find_event(&tr, "B:"), *d = find_event(&tr, "D:");
  assert_non_null(b);
  assert_non_null(d);
  const pneu_feedback_params *fb = &p.control.fb;
  const double xt = p.control.x_target;
  assert_close(xt - b->x, b->v * b->v / (2 * fb->decel) + fb->creep, 1e-6);
  assert_close(xt - d->x, d->v * fb->brake_time, 1e-6);
  assert_true(b->t < d->t);
  /* the fixed points play no part: moving them leaves the cycle as it was */
  pneu_params q = p;
  q.control.x_slow = 0.2;
  q.control.x_brake = 0.3;
  pneu_result r1, r2;
  run(&p, NULL, &r1); /* untraced, as q (output instants shape the steps) */
  run(&q, NULL, &r2);
  assert_close(r2.t_stop, r1.t_stop, 1e-12);
  assert_close(r2.error, r1.error, 1e-12);

  /* a delay: each command that long after its condition, which is now met earlier than the
   * command */
  p.control.fb.delay = 0.004;
  pneu_trace_clear(&tr);
  run(&p, &tr, &r);
  const pneu_event *bs = find_event(&tr, "B sensed"), *ds = find_event(&tr, "D sensed");
  b = find_event(&tr, "B:");
  d = find_event(&tr, "D:");
  assert_non_null(bs);
  assert_non_null(ds);
  assert_non_null(b);
  assert_non_null(d);
  assert_close(b->t - bs->t, 0.004, 1e-9);
  assert_close(d->t - ds->t, 0.004, 1e-9);
  assert_close(xt - bs->x, bs->v * bs->v / (2 * fb->decel) + fb->creep, 1e-6);
  pneu_trace_free(&tr);
}

static void steadier_than_fixed(void **state) {
  (void)state;
  pneu_params p;
  load_example(&p, "paper.json");
  double e_fixed[2], e_fb[2], t_fixed[2], t_fb[2];
  const double mass[2] = {4.0, 9.0};
  for (int k = 0; k < 2; ++k) {
    pneu_params q = p;
    q.carriage.mass = mass[k];
    pneu_result r;
    run(&q, NULL, &r);
    assert_true(r.stopped);
    e_fixed[k] = r.error;
    t_fixed[k] = r.t_stop;
    q.control.strategy = PNEU_STRATEGY_FEEDBACK;
    run(&q, NULL, &r);
    assert_true(r.stopped);
    e_fb[k] = r.error;
    t_fb[k] = r.t_stop;
  }
  assert_lt(fabs(e_fb[1] - e_fb[0]), fabs(e_fixed[1] - e_fixed[0]));
  (void)t_fixed;
  (void)t_fb;
}

static void circuit_level_refused(void **state) {
  (void)state;
  pneu_params p;
  load_example(&p, "paper.json");
  p.control.strategy = PNEU_STRATEGY_FEEDBACK;
  p.control.level = PNEU_LEVEL_CIRCUIT;
  pneu_error err;
  assert_int_equal(pneu_params_validate(&p, &err), PNEU_ECONSIST);
  assert_non_null(strstr(err.message, "feedback needs control.level program"));
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(noise_rms), cmocka_unit_test(rules_located),
      cmocka_unit_test(steadier_than_fixed), cmocka_unit_test(circuit_level_refused)};
  return cmocka_run_group_tests(tests, NULL, NULL);
}
