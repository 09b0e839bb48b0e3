/*
 * The air balance of a run (pneu_result.air_kg, exhaust_kg, gas_kg; src/solve/sim.c): the
 * supply's and the atmosphere's mass flows integrated by the trapezoidal rule at the output
 * instants and both sides of every event.
 *  - mass is conserved: the gas in all the chambers changes by what came from the supply less
 *    what went to the atmosphere, for the trapezoid ABCDE (on/off Р2), the bang-bang AFE (the
 *    proportional Р2, counter-pressure braking), the circuit level (spools, jet sensor, pilot)
 *    and the energy balance; within 5e-4 of the air drawn at the default sim.dt_out = 1 ms
 *    (measured: 1e-8 to 1.1e-4, the circuit level's fast jet-sensor flows the largest) and within
 *    5e-5 at dt_out / 4 (measured at most 1.6e-5: the quadrature's share falls, the solver's
 *    tolerance remains);
 *  - the air drawn exceeds what is left in the chambers above the start (the exhaust is >= 0),
 *    and without a trace the balance is not computed (NaN).
 */
#include "pneudrive/pneudrive.h"
#include "test_util.h"

static double imbalance(const pneu_params *p, pneu_result *r) {
  pneu_trace tr;
  run_cycle(p, &tr, r);
  pneu_trace_free(&tr);
  const double d = (r->gas_kg[1] - r->gas_kg[0]) - (r->air_kg - r->exhaust_kg);
  print_message("air %.6g kg, exhaust %.6g kg, gas %.6g -> %.6g kg, imbalance %.3g kg (%.3g of "
                "the air), dt_out %g s\n", r->air_kg, r->exhaust_kg, r->gas_kg[0], r->gas_kg[1],
                d, d / r->air_kg, p->sim.dt_out);
  return d;
}

static void conserved(const char *example, int thermal) {
  pneu_params p;
  load_example(&p, example);
  if (thermal >= 0) p.gas.thermal = thermal;
  pneu_result r;
  const double d1 = imbalance(&p, &r);
  assert_true(r.stopped);
  assert_true(r.air_kg > 0);
  assert_true(r.exhaust_kg >= 0);
  assert_lt(r.gas_kg[1] - r.gas_kg[0], r.air_kg);
  assert_close(d1, 0.0, 5e-4 * r.air_kg);
  p.sim.dt_out /= 4;
  const double d4 = imbalance(&p, &r);
  assert_close(d4, 0.0, 5e-5 * r.air_kg);
}

static void abcde(void **state) {
  (void)state;
  conserved("paper.json", -1);
}
static void afe(void **state) {
  (void)state;
  conserved("afe.json", -1);
}
static void circuit(void **state) {
  (void)state;
  conserved("paper_circuit.json", -1);
}
static void energy(void **state) {
  (void)state;
  conserved("afe.json", PNEU_THERMAL_ENERGY);
}

/* The full cycle (pneu_result.cycle_*, src/circuit/cycleair.c): the return stroke fills
 * chamber 2 to p_м at T_м at x_init and the exhaust restores the start. The return's air is
 * the closed form from the trace's last row, by a third party's arithmetic: chamber 2 of the
 * piston area S, dead length x02 and stroke L holds p2·S·(L - x + x02)/(R·T2) at the end and
 * p_м·S·(L - x_init + x02)/(R·T_м) after the return (relative 1e-9: the same doubles, a
 * different order of operations); the full cycle conserves mass as the forward stroke does
 * (5e-4 of the air drawn at dt_out = 1 ms): drawn = exhausted + the change of the chambers'
 * content (zero: the start is restored). */
static void full_cycle(const char *example, const char *set) {
  pneu_params p;
  load_example(&p, example);
  pneu_error err;
  if (set) assert_int_equal(pneu_params_set(&p, set, &err), PNEU_OK);
  pneu_trace tr;
  pneu_result r;
  run_cycle(&p, &tr, &r);
  const double *last = pneu_trace_row(&tr, tr.rows - 1);
  const double S = PNEU_PI * p.cylinder.bore * p.cylinder.bore / 4, L = p.cylinder.stroke;
  const double x02 = p.cylinder.x02, R = p.gas.R;
  const double m2 = last[PNEU_COL_P2] * S * (L - last[PNEU_COL_X] + x02) / (R * last[PNEU_COL_T2]);
  const double full = p.gas.p_supply * S * (L - p.carriage.x_init + x02) / (R * p.gas.T_supply);
  print_message("%s: forward %.6g kg, return %.6g kg (chamber 2 %.6g -> %.6g kg), cycle %.6g kg "
                "drawn, %.6g kg exhausted\n", example, r.air_kg, r.return_air_kg, m2, full,
                r.cycle_air_kg, r.cycle_exhaust_kg);
  assert_true(r.stopped);
  assert_rel(r.return_air_kg, full - m2, 1e-9);
  assert_rel(r.cycle_air_kg, r.air_kg + full - m2, 1e-9);
  assert_close(r.cycle_air_kg - r.cycle_exhaust_kg, 0.0, 5e-4 * r.cycle_air_kg);
  /* the exhaust is what came out in the forward stroke plus everything above the start */
  assert_rel(r.cycle_exhaust_kg - r.exhaust_kg, r.gas_kg[1] - r.gas_kg[0] + full - m2, 1e-9);
  pneu_trace_free(&tr);
}

static void cycle_abcde(void **state) {
  (void)state;
  full_cycle("paper.json", "control.x_close=0.363"); /* positioned: C at D */
}
static void cycle_afe(void **state) {
  (void)state;
  full_cycle("afe.json", NULL);
}
static void cycle_circuit(void **state) {
  (void)state;
  full_cycle("paper_circuit.json", NULL);
}

static void no_trace(void **state) {
  (void)state;
  pneu_params p;
  load_example(&p, "afe.json");
  pneu_sim *s = NULL;
  pneu_error err;
  pneu_result r;
  assert_int_equal(pneu_sim_create(&s, &p, &err), PNEU_OK);
  assert_int_equal(pneu_sim_run(s, NULL, &r, &err), PNEU_OK);
  pneu_sim_destroy(s);
  assert_true(isnan(r.air_kg) && isnan(r.exhaust_kg));
  assert_true(isnan(r.return_air_kg) && isnan(r.cycle_air_kg) && isnan(r.cycle_exhaust_kg));
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(abcde), cmocka_unit_test(afe), cmocka_unit_test(circuit),
      cmocka_unit_test(energy), cmocka_unit_test(cycle_abcde), cmocka_unit_test(cycle_afe),
      cmocka_unit_test(cycle_circuit), cmocka_unit_test(no_trace),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
