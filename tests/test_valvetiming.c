/*
 * The on/off valves' switching delay and opening lag (control.valve.*, src/circuit/valvetiming.c):
 *  - opening_first_order: after A at t = 0 the supply valve's opening is 0 until the delay t_d,
 *    then 1 - exp(-(t - t_d)/T_v), the closed form, within 2e-5 (the solver's tolerances, 1e-6
 *    relative and absolute on a state of scale 1, over the steps of the first 40 ms; measured
 *    5.1e-6);
 *  - delay_is_exact: every command the PLC issues (A, C, D of the tuned trapezoid) reaches its
 *    valve exactly t_d later: the timer events are located at t_cmd + t_d within 1e-9 s;
 *  - stepper_ramp: with control.valve.r2 = stepper the supply port opens linearly at the
 *    proportional Р2's rate, fully open at exactly stroke/(step·step_rate) = 20 ms and shut
 *    20 ms after C (1e-9 s), not delayed by control.valve.delay (7 ms), which still delays
 *    the brake valve;
 *  - small_limit: a delay and a lag of 1 µs give the instantaneous valve's stop within 5 µs and
 *    10 µm (the model is continuous in them; 0 and 0 are the instantaneous valve itself, whose
 *    traces tests/test_golden.c holds at 1e-9).
 */
#include <math.h>
#include <string.h>

#include "pneudrive/pneudrive.h"
#include "test_util.h"

#include "circuit/circuit.h"
#include "solve/sim_internal.h"

static void set(pneu_params *p, const char *kv) {
  pneu_error err;
  if (pneu_params_set(p, kv, &err)) {
    print_error("%s\n", err.message);
    fail();
  }
}

/* the tuned trapezoid of docs/optimal.md (positioned with instant valves) */
static void tuned(pneu_params *p) {
  load_example(p, "paper.json");
  set(p, "control.x_slow=0.342492873");
  set(p, "control.x_brake=0.348005472");
  set(p, "control.x_close=0.348005472");
}

static int state_of(const pneu_circuit *c, const char *name) {
  for (int i = 0; i < c->L.n; ++i)
    if (strcmp(c->state_name[i], name) == 0) return i;
  return -1;
}

static void opening_first_order(void **state) {
  (void)state;
  pneu_params p;
  tuned(&p);
  set(&p, "control.valve.delay=4ms");
  set(&p, "control.valve.tau=3ms");
  const double td = 0.004, tv = 0.003;
  pneu_error err;
  pneu_sim *s = NULL;
  assert_int_equal(pneu_sim_create(&s, &p, &err), PNEU_OK);
  pneu_circuit *c = pneu_sim_circuit(s);
  double *y = pneu_sim_state(s);
  pneu_circuit_initial(c, y);
  assert_int_equal(pneu_sim_step_restart(s, 0.0, 1, &err), PNEU_OK);
  const int is = state_of(c, "open_supply");
  assert_true(is >= 0);
  double t = 0.0, worst = 0.0;
  for (int k = 1; k <= 80; ++k) {
    const double tout = 5e-4 * k;
    assert_int_equal(pneu_sim_step_to(s, &t, tout, NULL, NULL, &err), PNEU_OK);
    const double want = t <= td ? 0.0 : 1.0 - exp(-(t - td) / tv);
    worst = fmax(worst, fabs(y[is] - want));
    assert_close(y[is], want, 2e-5);
  }
  print_message("supply opening against 1 - exp(-(t - %g)/%g): worst %.3g\n", td, tv, worst);
  pneu_sim_destroy(s);
}

static const pneu_event *find_event(const pneu_trace *tr, const char *what, int nth) {
  for (size_t i = 0; i < tr->nevents; ++i)
    if (strstr(tr->events[i].what, what) && nth-- == 0) return &tr->events[i];
  return NULL;
}

static void delay_is_exact(void **state) {
  (void)state;
  pneu_params p;
  tuned(&p);
  set(&p, "control.valve.delay=7ms");
  pneu_trace tr;
  pneu_result r;
  run_cycle(&p, &tr, &r);
  static const struct {
    const char *cmd, *valve;
  } pairs[] = {{"A: start", "supply: valve opens"},
               {"C: supply and drain closed", "supply: valve shuts"},
               {"C: supply and drain closed", "drain: valve shuts"},
               {"D: brake commanded", "brake: valve opens"}};
  for (size_t i = 0; i < sizeof pairs / sizeof pairs[0]; ++i) {
    const pneu_event *a = find_event(&tr, pairs[i].cmd, 0), *b = find_event(&tr, pairs[i].valve, 0);
    assert_non_null(a);
    assert_non_null(b);
    print_message("%-28s %.9f s -> %-20s %.9f s: %.3g s later\n", pairs[i].cmd, a->t,
                  pairs[i].valve, b->t, b->t - a->t);
    assert_close(b->t - a->t, 0.007, 1e-9);
  }
  /* the brake engages only once its valve opened */
  const pneu_event *br = find_event(&tr, "brake engaged", 0);
  assert_non_null(br);
  assert_true(br->t > find_event(&tr, "brake: valve opens", 0)->t);
  pneu_trace_free(&tr);
}

static void stepper_ramp(void **state) {
  (void)state;
  pneu_params p;
  tuned(&p);
  set(&p, "control.valve.r2=stepper");
  set(&p, "control.valve.delay=7ms"); /* the solenoids' only: not the stepper's */
  pneu_trace tr;
  pneu_result r;
  run_cycle(&p, &tr, &r);
  const pneu_prop_params *pp = &p.control.prop;
  const double ramp = pp->stroke / (pp->step * pp->step_rate);
  const pneu_event *open = find_event(&tr, "supply: fully open", 0);
  const pneu_event *cmd_c = find_event(&tr, "C: supply and drain closed", 0);
  const pneu_event *shut = find_event(&tr, "supply: shut", 0);
  assert_non_null(open);
  assert_non_null(cmd_c);
  assert_non_null(shut);
  print_message("ramp %.6f s: open at %.9f s, C at %.9f s, shut at %.9f s\n", ramp, open->t,
                cmd_c->t, shut->t);
  assert_close(ramp, 0.02, 1e-12);
  assert_close(open->t, ramp, 1e-9);
  assert_close(shut->t - cmd_c->t, ramp, 1e-9);
  const pneu_event *cmd_d = find_event(&tr, "D: brake commanded", 0);
  const pneu_event *brake = find_event(&tr, "brake: valve opens", 0);
  assert_non_null(cmd_d);
  assert_non_null(brake);
  assert_close(brake->t - cmd_d->t, 0.007, 1e-9);
  pneu_trace_free(&tr);
}

static void small_limit(void **state) {
  (void)state;
  pneu_params p, q;
  tuned(&p);
  q = p;
  set(&q, "control.valve.delay=1us");
  set(&q, "control.valve.tau=1us");
  pneu_trace t1, t2;
  pneu_result r1, r2;
  run_cycle(&p, &t1, &r1);
  run_cycle(&q, &t2, &r2);
  print_message("instant: stop %.6f s at %.6f m; 1 us: %.6f s at %.6f m\n", r1.t_stop, r1.x_stop,
                r2.t_stop, r2.x_stop);
  assert_true(r1.stopped && r2.stopped);
  assert_close(r2.t_stop, r1.t_stop, 5e-6);
  assert_close(r2.x_stop, r1.x_stop, 1e-5);
  pneu_trace_free(&t1);
  pneu_trace_free(&t2);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(opening_first_order), cmocka_unit_test(delay_is_exact),
      cmocka_unit_test(stepper_ramp), cmocka_unit_test(small_limit)};
  return cmocka_run_group_tests(tests, NULL, NULL);
}
