/*
 * Tuning: the shortest cycle at the required accuracy. Tuning the slow-down, brake and close
 * points of the reference cycle gives a feasible, shorter cycle that is positioned (at rest with
 * the supply and drain shut, within the accuracy over the dwell); a tighter accuracy cannot give
 * a shorter cycle. With the close point fixed beyond where the carriage stops (the article's
 * x_close), no point is feasible: the supply stays open and nothing proves the carriage stays.
 */
#include "pneudrive/pneudrive.h"
#include "test_util.h"

#include <stdlib.h>

#include "pneudrive/fit.h"

static void tune(double accuracy, pneu_tune_result *res) {
  pneu_params p;
  load_example(&p, "paper.json");
  pneu_fit_free fr[3] = {{"control.x_slow", 0.25, 0.36, ""},
                         {"control.x_brake", 0.33, 0.366, ""},
                         {"control.x_close", 0.33, 0.4, ""}};
  p.control.x_close = p.control.x_brake; /* a valid start: C with D */
  pneu_tune_options opt = pneu_tune_default_options();
  opt.accuracy = accuracy;
  pneu_error err;
  if (pneu_tune(&p, fr, 3, &opt, NULL, NULL, res, &err)) {
    print_error("%s\n", err.message);
    fail();
  }
  assert_true(res->feasible);
  /* the reported result is what the tuned parameters really do */
  pneu_sim *s;
  pneu_result r;
  assert_int_equal(pneu_sim_create(&s, &res->tuned, &err), PNEU_OK);
  assert_int_equal(pneu_sim_run(s, NULL, &r, &err), PNEU_OK);
  pneu_sim_destroy(s);
  assert_true(r.stopped && r.valves_final);
  assert_true(r.t_end >= r.t_stop + p.control.dwell - 1e-12);
  assert_close(r.t_stop, res->t_stop, 1e-12);
  assert_true(fabs(r.error_held) <= accuracy * (1 + 2e-3));
  assert_true(res->x[0] >= 0.25 && res->x[0] <= 0.36);
  assert_true(res->x[1] >= 0.33 && res->x[1] <= 0.366);
  assert_true(res->x[2] >= res->x[1] && res->x[2] <= r.x_stop); /* C before the stop */
}

static void open_supply_infeasible(void **state) {
  (void)state;
  pneu_params p;
  load_example(&p, "paper.json"); /* x_close 367.7 mm: beyond any rest inside the band */
  pneu_fit_free fr[2] = {{"control.x_slow", 0.25, 0.36, ""}, {"control.x_brake", 0.33, 0.366, ""}};
  pneu_tune_options opt = pneu_tune_default_options();
  opt.max_evals = 60;
  opt.starts = 2;
  pneu_tune_result *res = malloc(sizeof *res);
  assert_non_null(res);
  pneu_error err;
  assert_int_equal(pneu_tune(&p, fr, 2, &opt, NULL, NULL, res, &err), PNEU_OK);
  assert_false(res->feasible);
  free(res);
}

static void shorter_within_accuracy(void **state) {
  (void)state;
  pneu_tune_result *loose = malloc(sizeof *loose), *tight = malloc(sizeof *tight);
  assert_non_null(loose);
  assert_non_null(tight);
  tune(5e-4, loose);
  assert_lt(loose->t_stop, loose->t_stop0 - 0.05); /* at least 50 ms gained */
  tune(1e-4, tight);
  assert_true(tight->t_stop >= loose->t_stop - 2e-3); /* accuracy costs time, not the reverse */
  print_message("0.5 mm: %.4f s -> %.4f s; 0.1 mm: %.4f s\n", loose->t_stop0, loose->t_stop,
                tight->t_stop);
  free(loose);
  free(tight);
}

int main(void) {
  const struct CMUnitTest tests[] = {cmocka_unit_test(shorter_within_accuracy),
                                     cmocka_unit_test(open_supply_infeasible)};
  return cmocka_run_group_tests(tests, NULL, NULL);
}
