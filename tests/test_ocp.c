/*
 * The direct method of pneu_optimal (src/fit/ocp_direct.c) and its control, the spool rate
 * (control.strategy rate, src/circuit/propvalve.c):
 *   - a rate of ±1 moves the spool as a command of ±1 does (both at the stepper's maximum rate
 *     r to the stop): the multi-switch command of docs/optimal.md as a rate table gives the same
 *     stop bit for bit (1e-12 s, 1e-12 m);
 *   - a rate s < 1 moves it at s·r: from the centre at s = 0.5 the spool reaches its stop at
 *     1/(0.5 r) = 40 ms (the ramp's end event, 1e-9 s), where the full rate takes 20 ms;
 *   - on the reference drive (examples/afe.json, X = 363 mm, ±0.5 mm, 0.5 s dwell) with the
 *     two-switch start: the direct solution is positioned, no slower than the multi-switch
 *     command it starts from, reproduced by its own parameters (1e-9 s) and from the second
 *     start (1e-6 s), its forward-difference gradient within 1 % of central differences
 *     (2-norm), the last two refinement levels within 1 ms, and the whole optimal call within
 *     2,000 model runs;
 *   - with the three-switch start (the fastest bang-bang command found, on a jump of t_stop):
 *     no slower than it, reproduced (1e-9 s) and from the second start (1e-6 s), its gradient
 *     within 1 % of central differences;
 *   - at both solutions the costate's gradient within 2 % of central differences and the
 *     switching function's sign that of the minimum principle where the spool moves;
 *   - the direct commands of docs/optimal.md §3a are positioned over the dwell and over 3 s.
 */
#include "pneudrive/pneudrive.h"
#include "test_util.h"

#include <stdlib.h>

static pneu_result run(const pneu_params *p, pneu_trace *tr) {
  pneu_sim *sim = NULL;
  pneu_error err;
  pneu_result r = {0};
  if (pneu_sim_create(&sim, p, &err) || pneu_sim_run(sim, tr, &r, &err)) {
    print_error("%s\n", err.message);
    fail();
  }
  pneu_sim_destroy(sim);
  return r;
}

static void rate_matches_profile(void **state) {
  (void)state;
  pneu_params p;
  load_example(&p, "afe.json");
  p.control.strategy = PNEU_STRATEGY_PROFILE;
  p.control.profile.n = 3;
  const double tx[3] = {0.0, 0.4202, 0.4341}, uy[3] = {1, -1, 1};
  for (int i = 0; i < 3; ++i) p.control.profile.x[i] = tx[i], p.control.profile.y[i] = uy[i];
  p.control.t_brake = 0.4342;
  const pneu_result a = run(&p, NULL);
  p.control.strategy = PNEU_STRATEGY_RATE;
  const pneu_result b = run(&p, NULL);
  assert_true(a.stopped && b.stopped);
  assert_close(a.t_stop, b.t_stop, 1e-12);
  assert_close(a.x_stop, b.x_stop, 1e-12);
}

static void half_rate(void **state) {
  (void)state;
  pneu_params p;
  load_example(&p, "afe.json");
  p.control.strategy = PNEU_STRATEGY_RATE;
  const double r = p.control.prop.step_rate * p.control.prop.step / p.control.prop.stroke;
  for (int k = 0; k < 2; ++k) {
    const double s = k ? 0.5 : 1.0;
    p.control.profile.n = 2;
    p.control.profile.x[0] = 0.0, p.control.profile.y[0] = s;
    p.control.profile.x[1] = 0.3, p.control.profile.y[1] = -1.0;
    pneu_trace tr;
    pneu_trace_init(&tr);
    (void)run(&p, &tr);
    double t_end = NAN;
    for (size_t i = 0; i < tr.nevents && isnan(t_end); ++i)
      if (tr.events[i].kind == PNEU_EVENT_SPOOL && strstr(tr.events[i].what, "R2"))
        t_end = tr.events[i].t;
    pneu_trace_free(&tr);
    assert_close(t_end, 1.0 / (s * r), 1e-9);
  }
}

static pneu_optimal_result *direct(int switches) {
  pneu_params p;
  load_example(&p, "afe.json");
  pneu_optimal_options o = pneu_optimal_default_options();
  o.switches = switches;
  o.method = PNEU_OPTIMAL_DIRECT;
  o.tune_abcde = 0;
  o.pmp = 0;
  pneu_optimal_result *r = malloc(sizeof *r);
  assert_non_null(r);
  pneu_error err;
  if (pneu_optimal(&p, &o, r, &err)) {
    print_error("%s\n", err.message);
    fail();
  }
  return r;
}

/* At the solution: the costate's gradient agrees with central differences within 2 % (the
 * time and the holding margin, 2-norms), the margin is kept (>= 0.5 N of the 1 N asked: the
 * costate's run differs from the search's by the solver's noise, ~0.01 N), and the switching
 * function σ = r·λ_u has the sign of the minimum principle wherever the spool moves at a rate
 * of the grid (s = -sign σ; |σ| above 5 % of its largest): no point against it, some for it. */
static void costate_checks(const pneu_optimal_direct *d) {
  assert_true(d->adj_err <= 0.02);
  assert_true(d->adj_err_margin <= 0.02);
  assert_true(d->margin >= 0.5);
  assert_int_equal(d->sigma_violate, 0);
  assert_true(d->sigma_agree >= 10);
}

static void direct_reference(void **state) {
  (void)state;
  pneu_optimal_result *r = direct(2);
  const pneu_optimal_direct *d = &r->direct;
  assert_true(d->feasible && r->direct_cycle.feasible && r->multi.feasible);
  assert_true(fabs(r->direct_cycle.error_held) <= r->accuracy);
  assert_true(d->t <= r->multi.t_stop);
  const pneu_result own = run(&r->direct_cycle.params, NULL);
  assert_close(own.t_stop, d->t, 1e-9);
  assert_true(own.positioned);
  /* the second start converges to the same time */
  assert_close(d->t_second, d->t, 1e-6);
  /* the forward differences the search takes agree with central ones */
  assert_int_equal(d->grad_n, 2 * d->n + 1);
  assert_true(d->grad_err <= 0.01);
  assert_true(d->levels >= 2 && d->converged);
  assert_close(d->level_t[d->levels - 1], d->level_t[d->levels - 2], 1e-3);
  assert_true(r->cycles <= 2000);
  costate_checks(d);
  free(r);
}

/* From the fastest multi-switch command found (3 switches, docs/optimal.md §3; it lies on the
 * jump of the cycle time, src/fit/ocp_direct.c) the direct method is no slower than it,
 * reproduced by its own parameters (1e-9 s) and from the second start (1e-6 s), its
 * forward-difference gradient within 1 % of central differences. */
static void direct_no_slower_than_best(void **state) {
  (void)state;
  pneu_optimal_result *r = direct(3);
  const pneu_optimal_direct *d = &r->direct;
  assert_true(d->feasible && r->direct_cycle.feasible && r->multi.feasible);
  assert_true(d->t <= r->multi.t_stop);
  assert_true(d->t < r->afe.t_stop);
  const pneu_result own = run(&r->direct_cycle.params, NULL);
  assert_close(own.t_stop, d->t, 1e-9);
  assert_true(own.positioned);
  assert_close(d->t_second, d->t, 1e-6);
  assert_true(d->grad_err <= 0.01);
  costate_checks(d);
  free(r);
}

/* Without --switches the direct method starts from the fastest positioned multi-switch command
 * of 2, 3 and 4 switches (the direct optimum is local, docs/optimal.md §3a): the start is the
 * fastest of the three searched, the solution no slower than any of them, and the same as the
 * direct method started explicitly from that many switches (1e-9 s); the whole call within
 * 2,000 model runs. */
static void direct_default_start_is_fastest(void **state) {
  (void)state;
  pneu_optimal_result *r = direct(1);
  const pneu_optimal_direct *d = &r->direct;
  assert_true(r->switches >= 2 && r->switches <= 4);
  assert_true(d->feasible && r->direct_cycle.feasible && r->multi.feasible);
  int searched = 0;
  for (int n = 2; n <= 4; ++n) {
    const double t = r->t_multi_tried[n - 1];
    if (!isfinite(t)) continue;
    ++searched;
    assert_true(r->t_multi_tried[r->switches - 1] <= t);
    assert_true(d->t <= t);
  }
  assert_true(searched >= 2);
  assert_close(r->multi.t_stop, r->t_multi_tried[r->switches - 1], 0.0);
  assert_true(r->cycles <= 2000);
  pneu_optimal_result *e = direct(r->switches);
  assert_close(e->direct.t, d->t, 1e-9);
  assert_close(e->multi.t_stop, r->multi.t_stop, 1e-12);
  free(e);
  free(r);
}

/* docs/optimal.md §3a: both documented direct commands are positioned over the dwell (0.5 s)
 * and over 3 s. */
static void documented_direct_positioned(void **state) {
  (void)state;
  static const struct {
    int n;
    double x[7], y[7], t_brake;
  } cmd[2] = {{5,
               {0, 0.419332162, 0.42715587704, 0.43498086472, 0.43498186472},
               {1, -1, -1, 0.998240266, 0.998240268},
               0.434982865},
              {7,
               {0, 0.408668763, 0.408959829918, 0.409250896836, 0.412592690036, 0.415934483236,
                0.434546267836},
               {1, -1, -1, 1, 1, -1, -1},
               0.453158053}};
  for (int i = 0; i < 2; ++i)
    for (int dw = 0; dw < 2; ++dw) {
      pneu_params p;
      load_example(&p, "afe.json");
      p.control.strategy = PNEU_STRATEGY_RATE;
      p.control.profile.n = cmd[i].n;
      for (int k = 0; k < cmd[i].n; ++k)
        p.control.profile.x[k] = cmd[i].x[k], p.control.profile.y[k] = cmd[i].y[k];
      p.control.t_brake = cmd[i].t_brake;
      if (dw) p.control.dwell = 3.0;
      const pneu_result r = run(&p, NULL);
      assert_true(r.positioned);
      assert_true(fabs(r.error_held) <= p.control.accuracy);
    }
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(rate_matches_profile),
      cmocka_unit_test(half_rate),
      cmocka_unit_test(direct_reference),
      cmocka_unit_test(direct_no_slower_than_best),
      cmocka_unit_test(direct_default_start_is_fastest),
      cmocka_unit_test(documented_direct_positioned),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
