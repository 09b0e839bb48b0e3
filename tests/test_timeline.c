/*
 * The article's timeline as a reading (issue 16, item 5; docs/validation.md §5):
 * examples/paper_timeline.json is examples/paper.json with k_вт read as 230 N·s/m (the printed
 * 320 with its digits transposed), F_тр = 61 N from the article's steady force balance at that
 * k_вт, and the supply diameter identified again (6.24 mm). Checked with both solvers:
 *   - every target of examples/paper_targets.json within the article's tolerance, except the
 *     one this reading misses, P1 at the end of the acceleration (3.50 bar against 4.0 ± 0.3
 *     bar), held to its documented bound 0.6 bar so that a regression still fails;
 *   - the stage boundaries at the independent check's 0.10 / 0.36 / 0.52 / 0.64 s (± 10 ms);
 *   - the reading's premise: S·(3.8 - 1.6) bar = F_вн + k_вт·0.85 m/s + F_тр holds for the
 *     file's values (1 N), and is impossible with the printed 320 N·s/m and F_тр >= 0;
 *   - examples/paper.json keeps the printed 320 N·s/m.
 */
#include "pneudrive/pneudrive.h"
#include "test_util.h"

#include <math.h>
#include <string.h>

#include "pneudrive/fit.h"
#include "pneudrive/report.h"

static const target_bound misses[] = {
    {"acceleration.p1_end_Pa", 0.6e5}, /* 3.50 bar: the lower k_вт needs less pressure early */
};

static void check(int solver) {
  pneu_params p;
  load_example(&p, "paper_timeline.json");
  p.sim.solver = solver;
  pneu_error err;
  pneu_trace tr;
  pneu_result r;
  run_cycle(&p, &tr, &r);
  int missed;
  assert_int_equal(check_paper_targets(solver ? "paper_timeline rk45" : "paper_timeline bdf",
                                       &tr, &r, misses, sizeof misses / sizeof misses[0],
                                       &missed),
                   0);
  assert_int_equal(missed, 1);
  /* the stage boundaries of the independent check */
  pneu_report rep;
  assert_int_equal(pneu_report_analyse(&tr, NULL, &rep, &err), PNEU_OK);
  const double ends[] = {0.10, 0.36, 0.52, 0.64};
  const int stages[] = {PNEU_STAGE_ACCEL, PNEU_STAGE_STEADY, PNEU_STAGE_DECEL,
                        PNEU_STAGE_POSITIONING};
  for (int s = 0; s < 4; ++s) {
    assert_true(rep.stage[stages[s]].present);
    assert_close(rep.stage[stages[s]].t_end, ends[s], 0.01);
  }
  assert_true(r.stopped);
  pneu_trace_free(&tr);
}

static void timeline_bdf(void **state) {
  (void)state;
  check(0);
}

static void timeline_rk45(void **state) {
  (void)state;
  check(1);
}

static void force_balance(void **state) {
  (void)state;
  pneu_params p, printed;
  load_example(&p, "paper_timeline.json");
  load_example(&printed, "paper.json");
  const double S = PNEU_PI * p.cylinder.bore * p.cylinder.bore / 4;
  const double drive = S * (3.8e5 - 1.6e5), v = 0.85; /* the article's steady numbers */
  assert_close(drive, p.carriage.F_ext + p.carriage.k_visc * v + p.carriage.F_coulomb, 1.0);
  /* with the printed k_вт the friction would have to be negative */
  assert_close(printed.carriage.k_visc, 320.0, 0.0);
  assert_lt(drive, printed.carriage.F_ext + printed.carriage.k_visc * v);
  assert_lt(p.carriage.k_visc, (drive - p.carriage.F_ext) / v); /* <= 301 N·s/m */
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(timeline_bdf),
      cmocka_unit_test(timeline_rk45),
      cmocka_unit_test(force_balance),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
