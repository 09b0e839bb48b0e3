/*
 * Parameter sweeps (pneu_sweep_run): the grid is the stated full factorial product (values and
 * order in closed form); the results do not depend on the number of threads and equal a cycle
 * run on its own (a re-parametrised simulator keeps nothing of the previous point); an invalid
 * combination fails its point only; a larger supply port brings the slow-down point B earlier
 * (strictly); stage features are those of the recorded cycle; bad axes or features fail the
 * sweep as a whole.
 */
#include "pneudrive/pneudrive.h"
#include "test_util.h"

#include <stdlib.h>
#include <string.h>

#include "pneudrive/fit.h"
#include "pneudrive/sweep.h"

/* x_slow over 0.30..0.37 m (0.37 m is past x_brake: invalid), supply diameter over 5..8 mm */
static const pneu_sweep_axis grid[2] = {{{"control.x_slow", 0.30, 0.37, ""}, 3},
                                        {{"valve.supply.d", 0.005, 0.008, ""}, 4}};

static pneu_sweep_point *sweep_features(const pneu_sweep_axis *ax, int nax, int jobs,
                                        const char *const *features, int nfeatures) {
  pneu_params p;
  load_example(&p, "paper.json");
  const size_t n = pneu_sweep_size(ax, nax);
  assert_true(n > 0);
  pneu_sweep_point *pt = calloc(n, sizeof *pt);
  assert_non_null(pt);
  pneu_error err;
  const pneu_sweep_options opt = {.jobs = jobs, .features = features, .nfeatures = nfeatures};
  if (pneu_sweep_run(&p, ax, nax, &opt, pt, &err)) {
    print_error("%s\n", err.message);
    fail();
  }
  return pt;
}

static pneu_sweep_point *sweep(const pneu_sweep_axis *ax, int nax, int jobs) {
  return sweep_features(ax, nax, jobs, NULL, 0);
}

static void grid_values_and_order(void **state) {
  (void)state;
  assert_int_equal(pneu_sweep_size(grid, 2), 12);
  pneu_sweep_point *pt = sweep(grid, 2, 2);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 4; ++j) { /* the last axis fastest */
      const pneu_sweep_point *q = &pt[i * 4 + j];
      assert_close(q->value[0], 0.30 + i * (0.37 - 0.30) / 2, 1e-15);
      assert_close(q->value[1], 0.005 + j * (0.008 - 0.005) / 3, 1e-15);
    }
  free(pt);
}

static void invalid_point_fails_alone(void **state) {
  (void)state;
  pneu_sweep_point *pt = sweep(grid, 2, 2);
  for (int k = 0; k < 12; ++k) {
    if (k >= 8) { /* x_slow = 0.37 m > x_brake = 0.363 m */
      assert_int_equal(pt[k].status, PNEU_ECONSIST);
      assert_non_null(strstr(pt[k].message, "control.x_slow"));
    } else {
      assert_int_equal(pt[k].status, PNEU_OK);
    }
  }
  free(pt);
}

/* The same results on 1 and on 3 threads, and as each point run alone with a fresh simulator. */
static void independent_of_threads_and_order(void **state) {
  (void)state;
  pneu_sweep_point *one = sweep(grid, 2, 1), *three = sweep(grid, 2, 3);
  pneu_params base;
  load_example(&base, "paper.json");
  for (int k = 0; k < 8; ++k) {
    assert_int_equal(one[k].res.stats.steps, three[k].res.stats.steps);
    assert_true(one[k].res.stopped == three[k].res.stopped);
    assert_true(one[k].res.x_stop == three[k].res.x_stop);
    pneu_params p = base;
    p.control.x_slow = one[k].value[0];
    p.valve.supply.d = one[k].value[1];
    pneu_sim *s;
    pneu_result r;
    pneu_error err;
    assert_int_equal(pneu_sim_create(&s, &p, &err), PNEU_OK);
    assert_int_equal(pneu_sim_run(s, NULL, &r, &err), PNEU_OK);
    pneu_sim_destroy(s);
    /* bit for bit: the same steps, the same stop */
    assert_int_equal(one[k].res.stats.steps, r.stats.steps);
    assert_true(one[k].res.stopped == r.stopped);
    assert_true(one[k].res.x_stop == r.x_stop);
    assert_true(one[k].res.t_cmd[1] == r.t_cmd[1]);
  }
  free(one);
  free(three);
}

/* More supply flow, earlier arrival at the slow-down point: t_B falls strictly with d. */
static void larger_supply_earlier_slow_down(void **state) {
  (void)state;
  const pneu_sweep_axis d[1] = {{{"valve.supply.d", 0.005, 0.008, ""}, 6}};
  pneu_sweep_point *pt = sweep(d, 1, 2);
  for (int k = 0; k < 6; ++k) assert_int_equal(pt[k].status, PNEU_OK);
  for (int k = 1; k < 6; ++k) assert_lt(pt[k].res.t_cmd[1], pt[k - 1].res.t_cmd[1]);
  free(pt);
}

/* Stage features: those of a recorded cycle, run on its own (bit for bit); an absent stage NaN. */
static void features_of_recorded_cycles(void **state) {
  (void)state;
  static const char *const names[] = {"steady.v_mean_m_s", "positioning.t_end_s",
                                      "deceleration.p2_end_Pa", "final.t_stop_s"};
  const pneu_sweep_axis d[1] = {{{"control.x_brake", 0.359, 0.363, ""}, 3}};
  pneu_sweep_point *pt = sweep_features(d, 1, 2, names, 4);
  pneu_params base;
  load_example(&base, "paper.json");
  for (int k = 0; k < 3; ++k) {
    assert_int_equal(pt[k].status, PNEU_OK);
    pneu_params p = base;
    p.control.x_brake = pt[k].value[0];
    pneu_trace tr;
    pneu_result r;
    run_cycle(&p, &tr, &r);
    for (int f = 0; f < 4; ++f) {
      double v;
      int present;
      assert_int_equal(pneu_fit_feature(names[f], &tr, &r, &v, &present), PNEU_OK);
      if (present)
        assert_true(pt[k].feature[f] == v);
      else
        assert_true(isnan(pt[k].feature[f]));
    }
    pneu_trace_free(&tr);
  }
  /* the positioning stage ends at D, which comes later the further the brake point */
  assert_lt(pt[0].feature[1], pt[1].feature[1]);
  assert_lt(pt[1].feature[1], pt[2].feature[1]);
  free(pt);
}

/* The summary: the classes add up, the shortest cycle is the shortest at rest within the
 * accuracy, and a parameter without effect at the level is noticed. */
static void summary_of_a_sweep(void **state) {
  (void)state;
  pneu_sweep_point *pt = sweep(grid, 2, 2);
  const pneu_sweep_summary any = pneu_sweep_summarise(pt, 12, INFINITY);
  assert_int_equal(any.failed, 4); /* x_slow = 0.37 m */
  assert_int_equal(any.at_rest + any.moving + any.failed, 12);
  assert_int_equal(any.within, any.at_rest);
  assert_false(any.all_same);
  for (int k = 0; k < 12; ++k)
    if (pt[k].status == PNEU_OK && pt[k].res.stopped)
      assert_true(pt[any.best].res.t_stop <= pt[k].res.t_stop);
  const pneu_sweep_summary tight = pneu_sweep_summarise(pt, 12, 0.5e-3);
  assert_true(tight.within <= any.within);
  assert_int_equal(tight.npoints, 12); /* what the sweep chart is drawn from */
  assert_true(tight.accuracy == 0.5e-3 && isinf(any.accuracy));
  if (tight.best < 12) assert_true(fabs(pt[tight.best].res.error) <= 0.5e-3);
  free(pt);
  /* at the circuit level the jet sensor issues B: x_slow changes nothing */
  pneu_params p;
  load_example(&p, "paper_circuit.json");
  const pneu_sweep_axis slow[1] = {{{"control.x_slow", 0.30, 0.32, ""}, 3}};
  pneu_sweep_point q[3];
  pneu_error err;
  assert_int_equal(pneu_sweep_run(&p, slow, 1, NULL, q, &err), PNEU_OK);
  assert_true(pneu_sweep_summarise(q, 3, INFINITY).all_same);
}

static void bad_axes(void **state) {
  (void)state;
  pneu_params p;
  load_example(&p, "paper.json");
  pneu_sweep_point pt[4];
  pneu_error err;
  const pneu_sweep_axis unknown[1] = {{{"control.nothing", 0, 1, ""}, 2}};
  const pneu_sweep_options one = {.jobs = 1};
  assert_int_equal(pneu_sweep_run(&p, unknown, 1, &one, pt, &err), PNEU_EKEY);
  const pneu_sweep_axis twice[2] = {{{"control.x_slow", 0.3, 0.31, ""}, 2},
                                    {{"control.x_slow", 0.3, 0.31, ""}, 2}};
  assert_int_equal(pneu_sweep_run(&p, twice, 2, &one, pt, &err), PNEU_EKEY);
  assert_non_null(strstr(err.message, "control.x_slow"));
  const pneu_sweep_axis none[1] = {{{"control.x_slow", 0.3, 0.31, ""}, 0}};
  assert_int_equal(pneu_sweep_size(none, 1), 0);
  assert_int_equal(pneu_sweep_run(&p, none, 1, &one, pt, &err), PNEU_ERANGE);
  const pneu_sweep_axis huge[2] = {{{"control.x_slow", 0.3, 0.31, ""}, 1000},
                                   {{"valve.supply.d", 0.005, 0.006, ""}, 1000}};
  assert_int_equal(pneu_sweep_size(huge, 2), 0);
  assert_int_equal(pneu_sweep_run(&p, huge, 2, &one, pt, &err), PNEU_ELIMIT);
  static const char *const bad_feature[] = {"steady.speed"};
  const pneu_sweep_options feat = {.jobs = 1, .features = bad_feature, .nfeatures = 1};
  const pneu_sweep_axis ok_axis[1] = {{{"control.x_slow", 0.3, 0.31, ""}, 2}};
  assert_int_equal(pneu_sweep_run(&p, ok_axis, 1, &feat, pt, &err), PNEU_EKEY);
  assert_non_null(strstr(err.message, "steady.speed"));
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(grid_values_and_order),
      cmocka_unit_test(invalid_point_fails_alone),
      cmocka_unit_test(independent_of_threads_and_order),
      cmocka_unit_test(larger_supply_earlier_slow_down),
      cmocka_unit_test(features_of_recorded_cycles),
      cmocka_unit_test(summary_of_a_sweep),
      cmocka_unit_test(bad_axes),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
