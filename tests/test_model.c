/*
 * The model-exchange API (pneudrive/model.h) on its own, without a solver of pneudrive's: an
 * explicit midpoint loop at 20 µs with the crossings taken at the step (no localisation) gives
 * the reference cycle's command times within a few steps; the event update reports the reset
 * of the carriage's speed when it sticks; a parameter that changes the layout is refused with
 * the modes kept; inputs and variables behave as documented.
 */
#include <math.h>
#include <string.h>

#include "pneudrive/pneudrive.h"
#include "test_util.h"

static int crossed(const double *g0, const double *g1, int n) {
  for (int i = 0; i < n; ++i)
    if ((g0[i] < 0 && g1[i] >= 0) || (g0[i] > 0 && g1[i] <= 0)) return 1;
  return 0;
}

static void test_cycle_by_hand(void **state) {
  (void)state;
  pneu_params p;
  load_example(&p, "paper.json");
  pneu_trace tr;
  pneu_result ref;
  run_cycle(&p, &tr, &ref);
  pneu_model *m;
  pneu_error err;
  assert_int_equal(pneu_model_create(&m, &p, &err), PNEU_OK);
  const int n = pneu_model_state_count(m), ng = pneu_model_indicator_count(m);
  assert_true(n >= 7 && n <= 64 && ng >= 8 && ng <= 64);
  assert_string_equal(pneu_model_state_name(m, 0), "x");
  assert_string_equal(pneu_model_state_unit(m, 2), "Pa");
  assert_null(pneu_model_state_name(m, n));
  double y[64], k[64], ym[64], g0[64], g[64];
  pneu_model_initial(m, y);
  pneu_model_indicators(m, 0.0, y, g0);
  const double h = 2e-5;
  double t = 0.0, t_b = NAN, t_d = NAN, t_rest = NAN;
  int resets = 0;
  while (t < ref.t_end) {
    assert_int_equal(pneu_model_derivatives(m, t, y, k), PNEU_OK);
    for (int i = 0; i < n; ++i) ym[i] = y[i] + 0.5 * h * k[i];
    assert_int_equal(pneu_model_derivatives(m, t + 0.5 * h, ym, k), PNEU_OK);
    for (int i = 0; i < n; ++i) y[i] += h * k[i];
    t += h;
    pneu_model_indicators(m, t, y, g);
    if (!crossed(g0, g, ng)) {
      memcpy(g0, g, sizeof(double) * (size_t)ng);
      continue;
    }
    int changed = 0;
    pneu_event ev[16];
    const int ne = pneu_model_event_update(m, t, y, g0, &changed, ev, 16);
    assert_true(ne >= 1);
    resets += changed;
    const pneu_model_modes md = pneu_model_get_modes(m);
    if (md.phase == PNEU_PHASE_SLOW && isnan(t_b)) t_b = t;
    if (md.phase == PNEU_PHASE_BRAKE && isnan(t_d)) t_d = t;
    if (md.stopped && isnan(t_rest)) {
      t_rest = t;
      assert_true(changed);    /* the carriage stuck: its speed was reset */
      assert_true(y[1] == 0.0); /* to exactly 0 */
    }
    pneu_model_indicators(m, t, y, g0);
  }
  print_message("midpoint 20 us, events at the step: B %.6f (ref %.6f), D %.6f (ref %.6f), rest "
                "%.6f (ref %.6f) s\n", t_b, ref.t_cmd[1], t_d, ref.t_cmd[3], t_rest, ref.t_cmd[4]);
  /* an event taken at the end of the step that sees it is up to one step late, each */
  assert_close(t_b, ref.t_cmd[1], 3 * h);
  assert_close(t_d, ref.t_cmd[3], 5 * h);
  assert_close(t_rest, ref.t_cmd[4], 5 * h);
  assert_close(y[0], ref.x_stop, 1e-4);
  assert_true(resets >= 1);
  pneu_model_destroy(m);
  pneu_trace_free(&tr);
}

static void test_params_and_inputs(void **state) {
  (void)state;
  pneu_params p;
  load_example(&p, "paper.json");
  pneu_model *m;
  pneu_error err;
  assert_int_equal(pneu_model_create(&m, &p, &err), PNEU_OK);
  double y[64];
  pneu_model_initial(m, y);
  /* a layout change is refused, a threshold accepted */
  pneu_params q = p;
  q.control.level = PNEU_LEVEL_CIRCUIT;
  assert_int_equal(pneu_model_set_params(m, &q, &err), PNEU_ECONSIST);
  assert_int_equal(pneu_model_get_modes(m).phase, PNEU_PHASE_ACCEL);
  q = p;
  q.control.x_slow = 0.30;
  assert_int_equal(pneu_model_set_params(m, &q, &err), PNEU_OK);
  assert_close(pneu_model_params(m)->control.x_slow, 0.30, 0.0);
  q.cylinder.bore = 0.0; /* invalid: validated first */
  assert_int_equal(pneu_model_set_params(m, &q, &err), PNEU_ERANGE);
  /* the force acts in the derivatives at once: F_ext towards -x lowers the acceleration by
   * dF/m while the carriage slides */
  assert_int_equal(pneu_model_set_input(m, PNEU_INPUT_F_EXT, NAN), PNEU_EINVAL);
  assert_int_equal(pneu_model_set_input(m, PNEU_INPUT_COUNT, 1.0), PNEU_EINVAL);
  assert_close(pneu_model_get_input(m, PNEU_INPUT_F_EXT), p.carriage.F_ext, 0.0);
  assert_true(pneu_model_input_used(m, PNEU_INPUT_CMD_SUPPLY));
  assert_string_equal(pneu_model_input_name(PNEU_INPUT_CMD_BRAKE), "cmd_brake");
  /* every value reference unique, every parameter variable a key (pneu_param_lookup) */
  const int nv = pneu_model_var_count(m);
  for (int i = 0; i < nv; ++i) {
    const pneu_model_var *v = pneu_model_var_at(m, i);
    assert_ptr_equal(pneu_model_var_find(m, v->vr), v);
    assert_int_equal(pneu_model_var_index(m, v), i);
    if (v->kind == PNEU_VARK_PARAM) {
      const pneu_param_info *in = pneu_model_var_param(m, v);
      pneu_param_info w;
      assert_non_null(in);
      assert_string_equal(in->key, v->name);
      assert_int_equal(pneu_param_lookup(&p, v->name, &w), 1);
      assert_int_equal(w.offset, in->offset);
    }
  }
  assert_null(pneu_model_var_find(m, 999999));
  pneu_model_destroy(m);
}

/* A snapshot of the model's own state: taken at the start, then the inputs, a threshold and
 * external commands with the brake changed and applied by an event update (phase D, α asked
 * for); restored: the phase, the inputs, the parameter and the switch are the snapshot's and
 * the derivatives at the same (t, y) are the same bit for bit, any number of times: in the
 * first round the threshold differs (the circuit is rebuilt from the snapshot's parameters), in
 * the second the parameters are the snapshot's (the circuit built once is kept: only the modes
 * and inputs come back). Parameters set again unchanged keep the modes and the force input. A
 * snapshot of another layout is refused with the model unchanged. */
static void test_snapshot(void **state) {
  (void)state;
  pneu_params p;
  load_example(&p, "paper.json");
  pneu_model *m, *other;
  pneu_error err;
  assert_int_equal(pneu_model_create(&m, &p, &err), PNEU_OK);
  double y[64], y0[64], d0[64], d[64];
  pneu_model_initial(m, y);
  const int n = pneu_model_state_count(m);
  memcpy(y0, y, sizeof(double) * (size_t)n);
  assert_int_equal(pneu_model_derivatives(m, 0.0, y, d0), PNEU_OK);
  pneu_model_snapshot *s = pneu_model_snapshot_take(m);
  assert_non_null(s);
  for (int round = 0; round < 2; ++round) {
    pneu_params q = p;
    if (round == 0) q.control.x_slow = 0.30;
    assert_int_equal(pneu_model_set_params(m, &q, &err), PNEU_OK);
    assert_int_equal(pneu_model_set_input(m, PNEU_INPUT_F_EXT, p.carriage.F_ext + 500.0), PNEU_OK);
    assert_int_equal(pneu_model_set_input(m, PNEU_INPUT_CMD_BRAKE, 1.0), PNEU_OK);
    pneu_model_set_external(m, 1);
    int changed = 0;
    (void)pneu_model_event_update(m, 0.0, y, NULL, &changed, NULL, 0);
    assert_int_equal(pneu_model_get_modes(m).phase, PNEU_PHASE_BRAKE);
    assert_int_equal(pneu_model_derivatives(m, 0.0, y0, d), PNEU_OK);
    assert_true(memcmp(d, d0, sizeof(double) * (size_t)n) != 0); /* 500 N more: another v' */
    assert_int_equal(pneu_model_snapshot_restore(m, s, &err), PNEU_OK);
    assert_int_equal(pneu_model_get_modes(m).phase, PNEU_PHASE_ACCEL);
    assert_false(pneu_model_external(m));
    assert_true(pneu_model_get_input(m, PNEU_INPUT_F_EXT) == p.carriage.F_ext);
    assert_true(pneu_model_get_input(m, PNEU_INPUT_CMD_BRAKE) == 0.0);
    assert_true(pneu_model_params(m)->control.x_slow == p.control.x_slow);
    assert_int_equal(pneu_model_derivatives(m, 0.0, y0, d), PNEU_OK);
    assert_memory_equal(d, d0, sizeof(double) * (size_t)n);
  }
  /* the same parameters again: the phase and the 500 N input stay, so do the derivatives */
  double d500[64];
  assert_int_equal(pneu_model_set_input(m, PNEU_INPUT_F_EXT, p.carriage.F_ext + 500.0), PNEU_OK);
  assert_int_equal(pneu_model_set_input(m, PNEU_INPUT_CMD_BRAKE, 1.0), PNEU_OK);
  pneu_model_set_external(m, 1);
  (void)pneu_model_event_update(m, 0.0, y, NULL, NULL, NULL, 0);
  assert_int_equal(pneu_model_derivatives(m, 0.0, y0, d500), PNEU_OK);
  assert_int_equal(pneu_model_set_params(m, &p, &err), PNEU_OK);
  assert_int_equal(pneu_model_get_modes(m).phase, PNEU_PHASE_BRAKE);
  assert_true(pneu_model_get_input(m, PNEU_INPUT_F_EXT) == p.carriage.F_ext + 500.0);
  assert_int_equal(pneu_model_derivatives(m, 0.0, y0, d), PNEU_OK);
  assert_memory_equal(d, d500, sizeof(double) * (size_t)n);
  assert_true(memcmp(d, d0, sizeof(double) * (size_t)n) != 0);
  assert_int_equal(pneu_model_snapshot_restore(m, s, &err), PNEU_OK);
  pneu_params c = p;
  c.control.level = PNEU_LEVEL_CIRCUIT;
  assert_int_equal(pneu_model_create(&other, &c, &err), PNEU_OK);
  pneu_model_snapshot_update(s, other);
  assert_int_equal(pneu_model_snapshot_restore(m, s, &err), PNEU_ECONSIST);
  assert_int_equal(pneu_model_params(m)->control.level, PNEU_LEVEL_PROGRAM);
  assert_int_equal(pneu_model_snapshot_restore(m, NULL, &err), PNEU_EINVAL);
  pneu_model_snapshot_free(s);
  pneu_model_snapshot_free(NULL);
  pneu_model_destroy(other);
  pneu_model_destroy(m);
}

int main(void) {
  const struct CMUnitTest tests[] = {cmocka_unit_test(test_cycle_by_hand),
                                     cmocka_unit_test(test_params_and_inputs),
                                     cmocka_unit_test(test_snapshot)};
  return cmocka_run_group_tests(tests, NULL, NULL);
}
