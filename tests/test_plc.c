/*
 * The PLC's named event indicators (src/control/plc.c): which indicator stands for which
 * command at each level, what firing it issues, and that a latched command's indicator is +1.
 */
#include "pneudrive/pneudrive.h"
#include "test_util.h"

#include "control/plc.h"

static void program_level(void **state) {
  (void)state;
  pneu_params p;
  pneu_params_default(&p);
  pneu_plc plc;
  pneu_plc_start(&plc, PNEU_LEVEL_PROGRAM);
  const pneu_plc_inputs in = {.x = 0.2};
  double g[PNEU_PLC_NROOTS];
  pneu_plc_roots(&plc, &p.control, &in, g);
  assert_close(g[PNEU_PLC_IND_SLOW], 0.2 - p.control.x_slow, 1e-15);
  assert_close(g[PNEU_PLC_IND_BRAKE], 0.2 - p.control.x_brake, 1e-15);
  assert_close(g[PNEU_PLC_IND_CLOSE], 0.2 - p.control.x_close, 1e-15);
  for (int i = 0; i < PNEU_PLC_NROOTS; ++i) assert_true(pneu_plc_armed(&plc, i));
  assert_int_equal(pneu_plc_fire(&plc, PNEU_PLC_IND_SLOW, -1), 0); /* falling: nothing */
  assert_int_equal(pneu_plc_fire(&plc, PNEU_PLC_IND_SLOW, +1), 1u << PNEU_PHASE_SLOW);
  assert_int_equal(plc.phase, PNEU_PHASE_SLOW);
  assert_false(pneu_plc_armed(&plc, PNEU_PLC_IND_SLOW));
  assert_int_equal(pneu_plc_fire(&plc, PNEU_PLC_IND_SLOW, +1), 0); /* latched */
  assert_int_equal(pneu_plc_fire(&plc, PNEU_PLC_IND_CLOSE, +1), 1u << PNEU_PHASE_CLOSED);
  assert_int_equal(pneu_plc_fire(&plc, PNEU_PLC_IND_BRAKE, +1), 1u << PNEU_PHASE_BRAKE);
  assert_int_equal(plc.phase, PNEU_PHASE_BRAKE);
  pneu_plc_roots(&plc, &p.control, &in, g);
  for (int i = 0; i < PNEU_PLC_NROOTS; ++i) assert_true(g[i] == 1.0);
}

static void circuit_level(void **state) {
  (void)state;
  pneu_params p;
  pneu_params_default(&p);
  pneu_plc plc;
  pneu_plc_start(&plc, PNEU_LEVEL_CIRCUIT);
  const pneu_plc_inputs in = {.dd_slow = 1000.0, .dd_brake = 500.0};
  double g[PNEU_PLC_NROOTS];
  pneu_plc_roots(&plc, &p.control, &in, g);
  assert_close(g[PNEU_PLC_IND_SLOW], 1000.0 - p.control.dp_slow, 1e-9);
  assert_close(g[PNEU_PLC_IND_BRAKE], 500.0 - p.control.dp_brake, 1e-9);
  assert_true(g[PNEU_PLC_IND_CLOSE] == 1.0);               /* no C indicator: C comes with D */
  assert_false(pneu_plc_armed(&plc, PNEU_PLC_IND_CLOSE));
  assert_int_equal(pneu_plc_fire(&plc, PNEU_PLC_IND_BRAKE, +1),
                   (1u << PNEU_PHASE_BRAKE) | (1u << PNEU_PHASE_CLOSED));
  assert_int_equal(plc.supply, 0);
}

int main(void) {
  const struct CMUnitTest tests[] = {cmocka_unit_test(program_level),
                                     cmocka_unit_test(circuit_level)};
  return cmocka_run_group_tests(tests, NULL, NULL);
}
