/*
 * The article's reported cycle (examples/paper_targets.json, docs/validation.md §1) against both
 * example files and both solvers. Every target is checked: within the article's tolerance, or,
 * for the deviations documented in docs/validation.md, within the stated wider bound (so a
 * regression that worsens them still fails). Also: P1 and P2 rise during deceleration and
 * positioning, and the carriage is braked and at rest at the end. And the fact the documented
 * deviation of D rests on (docs/validation.md §3): from just after B to the brake point the drain
 * chamber is all but sealed, so P2 follows the adiabat P2·L2^k = const.
 */
#include "pneudrive/pneudrive.h"
#include "test_util.h"

#include <math.h>
#include <string.h>

#include "pneudrive/fit.h"
#include "pneudrive/pneudrive.h"
#include "pneudrive/report.h"

/* Documented deviations (docs/validation.md §3): feature and the bound |model - article|. */
static const target_bound deviations[] = {
    {"positioning.t_end_s", 0.09}, /* the carriage reaches the brake point 70-80 ms early */
    {"braking.t_start_s", 0.09},
};

/* P2 where the carriage first passes x, interpolated linearly in x between trace rows. */
static double p2_at(const pneu_trace *tr, double x) {
  for (size_t i = 1; i < tr->rows; ++i) {
    const double *a = pneu_trace_row(tr, i - 1), *b = pneu_trace_row(tr, i);
    if (a[PNEU_COL_X] < x && x <= b[PNEU_COL_X]) {
      const double w = (x - a[PNEU_COL_X]) / (b[PNEU_COL_X] - a[PNEU_COL_X]);
      return a[PNEU_COL_P2] + w * (b[PNEU_COL_P2] - a[PNEU_COL_P2]);
    }
  }
  fail_msg("the carriage never passes x = %g m", x);
  return 0.0;
}

/* From 5 mm after B (the circuit level's spool 4 needs a few mm to shut the bypass) to the brake
 * point, P2 stays on the adiabat through its state there, below it by the mass the 0.4 mm
 * throttle lets out: p ∝ (m/W)^k, so P2/P2_adiabat = (m_D/m_B)^k, here 0.98 to 1 (≤ 2 % of the
 * pressure, ≈ 1 % of the mass). */
static void check_adiabat(const pneu_params *p, const pneu_trace *tr) {
  const double L = p->cylinder.stroke, x02 = p->cylinder.x02, k = p->gas.k;
  const double xB = p->control.x_slow + 0.005, xD = p->control.x_brake;
  const double pB = p2_at(tr, xB), pD = p2_at(tr, xD);
  const double adiabat = pB * pow((L - xB + x02) / (L - xD + x02), k);
  print_message("P2 at the brake point %.4g bar, on the adiabat from B %.4g bar\n", pD / 1e5,
                adiabat / 1e5);
  assert_lt(0.98 * adiabat, pD);
  assert_lt(pD, adiabat);
}

static void check(const char *file, int solver) {
  pneu_params p;
  pneu_error err;
  load_example(&p, file);
  p.sim.solver = solver;
  pneu_trace tr;
  pneu_result r;
  run_cycle(&p, &tr, &r);
  char label[64];
  snprintf(label, sizeof label, "%s %s", file, solver ? "rk45" : "bdf");
  assert_int_equal(
      check_paper_targets(label, &tr, &r, deviations, sizeof deviations / sizeof deviations[0],
                          NULL),
      0);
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
  check_adiabat(&p, &tr);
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
