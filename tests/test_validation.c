/*
 * The article's reported cycle (examples/paper_targets.json, MODEL_NOTES §2) against both
 * example files and both solvers. Every target is checked: within the article's tolerance, or,
 * for the deviations documented in docs/validation.md, within the stated wider bound (so a
 * regression that worsens them still fails). Also: P1 and P2 rise during deceleration and
 * positioning, and the carriage is braked and at rest at the end.
 */
#include "pneudrive/pneudrive.h"
#include "test_util.h"

#include <string.h>

#include "pneudrive/fit.h"
#include "pneudrive/pneudrive.h"
#include "pneudrive/report.h"

/* Documented deviations (docs/validation.md §3): feature and the bound |model - article|. */
static const struct { const char *feature; double bound; } deviations[] = {
    {"positioning.t_end_s", 0.09}, /* the carriage reaches the brake point 70-80 ms early */
    {"braking.t_start_s", 0.09},
};

static double allowed(const pneu_fit_target *t) {
  for (size_t i = 0; i < sizeof deviations / sizeof deviations[0]; ++i)
    if (strcmp(deviations[i].feature, t->feature) == 0) return deviations[i].bound;
  return t->tol;
}

static void check(const char *file, int solver) {
  pneu_params p;
  pneu_error err;
  char path[512];
  snprintf(path, sizeof path, "%s/examples/%s", PNEU_SOURCE_DIR, file);
  pneu_params_default(&p);
  assert_int_equal(pneu_params_load_file(&p, path, &err), PNEU_OK);
  p.sim.solver = solver;
  pneu_fit_target tg[PNEU_FIT_MAX_TARGETS];
  int n;
  assert_int_equal(pneu_fit_load_targets(PNEU_SOURCE_DIR "/examples/paper_targets.json", tg,
                                         PNEU_FIT_MAX_TARGETS, &n, &err), PNEU_OK);
  pneu_trace tr;
  pneu_result r;
  run_cycle(&p, &tr, &r);
  int bad = 0;
  for (int i = 0; i < n; ++i) {
    double v;
    int present;
    assert_int_equal(pneu_fit_feature(tg[i].feature, &tr, &r, &v, &present), PNEU_OK);
    const double lim = allowed(&tg[i]);
    const int ok = present && fabs(v - tg[i].value) <= lim;
    print_message("%-20s %-6s %-24s model %10.5g  article %10.5g  tol %8.3g  allowed %8.3g %s\n",
                  file, solver ? "rk45" : "bdf", tg[i].feature, v, tg[i].value, tg[i].tol, lim,
                  ok ? (lim > tg[i].tol ? "deviation (documented)" : "ok") : "FAIL");
    bad += !ok;
  }
  assert_int_equal(bad, 0);
  /* pressures rise through deceleration and positioning */
  pneu_report rep;
  assert_int_equal(pneu_report_analyse(&tr, NULL, &rep, &err), PNEU_OK);
  const pneu_stage_report *steady = &rep.stage[PNEU_STAGE_STEADY];
  const pneu_stage_report *dec = &rep.stage[PNEU_STAGE_DECEL];
  const pneu_stage_report *pos = &rep.stage[PNEU_STAGE_POSITIONING];
  assert_true(dec->present && pos->present);
  assert_lt(steady->p1_end, dec->p1_end);
  assert_lt(dec->p1_end, pos->p1_end);
  assert_lt(steady->p2_end, dec->p2_end);
  assert_lt(dec->p2_end, pos->p2_end);
  /* braked, at rest afterwards */
  assert_true(r.stopped);
  const double *last = pneu_trace_row(&tr, tr.rows - 1);
  assert_close(last[PNEU_COL_V], 0.0, 1e-12);
  assert_lt(0.0, last[PNEU_COL_FBRAKE]);
  pneu_trace_free(&tr);
}

static void program_bdf(void **state) { (void)state; check("paper.json", PNEU_SOLVER_BDF); }
static void program_rk45(void **state) { (void)state; check("paper.json", PNEU_SOLVER_RK45); }
static void circuit_bdf(void **state) { (void)state; check("paper_circuit.json", PNEU_SOLVER_BDF); }
static void circuit_rk45(void **state) { (void)state; check("paper_circuit.json", PNEU_SOLVER_RK45); }

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(program_bdf), cmocka_unit_test(program_rk45),
      cmocka_unit_test(circuit_bdf), cmocka_unit_test(circuit_rk45),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
