/*
 * The direct method's run and costate (src/solve/ocp_traj.c, src/solve/ocp_adjoint.c), on the
 * reference drive (examples/afe.json) with the three-switch rate command of docs/optimal.md §3:
 *   - the stepped run is pneu_sim_run: the same t_stop, x_stop and held error (1e-9 s, 1e-9 m);
 *     where the carriage sticks at its first rest, t_rest = t_stop;
 *   - the jump of the cycle time: braked 10 µs later (t_brake 0.45316 -> 0.45317 s) the
 *     carriage no longer sticks (the holding margin changes sign), slides back and rests
 *     > 2 ms later, while the first rest moves by less than 20 µs: the cost and the margin of
 *     the direct method are continuous where t_stop is not;
 *   - the gradients of the first rest's time, position and holding margin with respect to the
 *     command's 7 variables (t0, three interval lengths, three rates), from the costate
 *     integrated backwards, agree with central differences of whole runs within 2 % (2-norm).
 */
#include "pneudrive/pneudrive.h"
#include "test_util.h"

#include <stdlib.h>

#include "solve/ocp_adjoint.h"
#include "solve/ocp_traj.h"

/* The command z = (t0, h1, h2, h3, s1, s2, s3) [s, 1] on q: +1 from 0, s_k from t0 + Σh_<k,
 * the brake at t0 + Σh. */
static void apply(pneu_params *q, const double *z) {
  q->control.strategy = PNEU_STRATEGY_RATE;
  q->control.profile.n = 4;
  q->control.profile.x[0] = 0.0, q->control.profile.y[0] = 1.0;
  double t = z[0];
  for (int k = 0; k < 3; ++k) {
    q->control.profile.x[1 + k] = t;
    q->control.profile.y[1 + k] = z[4 + k];
    t += z[1 + k];
  }
  q->control.t_brake = t;
}

/* docs/optimal.md §3's three-switch command, braked at tb */
static void three_switch(double *z, double tb) {
  const double t[3] = {0.408668763, 0.409250897, 0.415934484};
  z[0] = t[0], z[1] = t[1] - t[0], z[2] = t[2] - t[1], z[3] = tb - t[2];
  z[4] = -1.0, z[5] = 1.0, z[6] = -1.0;
}

static pneu_sim *sim_for(pneu_params *p) {
  load_example(p, "afe.json");
  pneu_sim *sim = NULL;
  pneu_error err;
  if (pneu_sim_create(&sim, p, &err)) {
    print_error("%s\n", err.message);
    fail();
  }
  return sim;
}

static ocp_cycle cycle(pneu_sim *sim, const pneu_params *q, ocp_traj *tr) {
  ocp_cycle o = {0};
  pneu_error err;
  if (pneu_ocp_cycle_run(sim, q, tr, &o, &err)) {
    print_error("%s\n", err.message);
    fail();
  }
  return o;
}

static pneu_result sim_run(pneu_sim *sim, const pneu_params *q) {
  pneu_result r = {0};
  pneu_error err;
  if (pneu_sim_set_params(sim, q, &err) || pneu_sim_run(sim, NULL, &r, &err)) {
    print_error("%s\n", err.message);
    fail();
  }
  return r;
}

static void stepped_run_is_sim_run(void **state) {
  (void)state;
  pneu_params p;
  pneu_sim *sim = sim_for(&p);
  double z[7];
  for (int k = 0; k < 2; ++k) {
    three_switch(z, k ? 0.45317 : 0.45316);
    apply(&p, z);
    const pneu_result r = sim_run(sim, &p);
    const ocp_cycle o = cycle(sim, &p, NULL);
    assert_true(r.stopped && o.stopped && o.rested && o.valves_final == r.valves_final);
    assert_close(o.t_stop, r.t_stop, 1e-9);
    assert_close(o.x_stop, r.x_stop, 1e-9);
    assert_close(o.error_held, r.error_held, 1e-9);
    if (k == 0) assert_close(o.t_rest, r.t_stop, 1e-12); /* it sticks at its first rest */
  }
  pneu_sim_destroy(sim);
}

static void first_rest_continuous_across_the_jump(void **state) {
  (void)state;
  pneu_params p;
  pneu_sim *sim = sim_for(&p);
  double z[7];
  ocp_cycle o[2];
  for (int k = 0; k < 2; ++k) {
    three_switch(z, k ? 0.45317 : 0.45316);
    apply(&p, z);
    o[k] = cycle(sim, &p, NULL);
  }
  assert_true(o[0].margin > 0 && o[1].margin < 0);
  assert_true(o[1].t_stop - o[0].t_stop > 2e-3);
  assert_true(fabs(o[1].t_rest - o[0].t_rest) < 2e-5);
  assert_true(fabs(o[1].margin - o[0].margin) < 1.0); /* ~0.3 N per µs of t_brake */
  pneu_sim_destroy(sim);
}

/* the three functions of the first rest at z: time, position, margin */
static void rest_values(pneu_sim *sim, pneu_params *q, const double *z, double *v) {
  apply(q, z);
  const ocp_cycle o = cycle(sim, q, NULL);
  assert_true(o.rested);
  v[0] = o.t_rest, v[1] = o.x_rest, v[2] = o.margin;
}

static void costate_gradient_central(void **state) {
  (void)state;
  pneu_params p;
  pneu_sim *sim = sim_for(&p);
  double z[7];
  three_switch(z, 0.4531);
  z[4] = -0.9, z[5] = 0.9, z[6] = -0.9; /* rates inside their bounds: central differences */
  apply(&p, z);
  ocp_traj tr = {.dt = PNEU_OCP_DT_COSTATE};
  ocp_costate cs = {0};
  pneu_error err;
  const ocp_cycle o = cycle(sim, &p, &tr);
  assert_true(o.rested);
  if (pneu_ocp_costate_solve(sim, &tr, &cs, &err)) {
    print_error("%s\n", err.message);
    fail();
  }
  double g[OCP_NF * 7];
  pneu_ocp_costate_gradient(sim, &tr, &cs, &p, 3, 1.0, g);
  double cd[3][7];
  for (int j = 0; j < 7; ++j) {
    const double h = j < 4 ? 1e-4 : 0.01;
    double zp[7], vp[3], vm[3];
    memcpy(zp, z, sizeof zp);
    zp[j] = z[j] + h;
    rest_values(sim, &p, zp, vp);
    zp[j] = z[j] - h;
    rest_values(sim, &p, zp, vm);
    for (int f = 0; f < 3; ++f) cd[f][j] = (vp[f] - vm[f]) / (2 * h);
  }
  for (int f = 0; f < 3; ++f) {
    double num = 0.0, den = 0.0;
    for (int j = 0; j < 7; ++j) {
      const double a = g[f * 7 + j];
      num += (a - cd[f][j]) * (a - cd[f][j]);
      den += cd[f][j] * cd[f][j];
      print_message("f %d z%d: costate %.6g central %.6g\n", f, j, a, cd[f][j]);
    }
    assert_true(den > 0);
    assert_true(sqrt(num / den) <= 0.02);
  }
  pneu_ocp_costate_free(&cs);
  pneu_ocp_traj_free(&tr);
  pneu_sim_destroy(sim);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(stepped_run_is_sim_run),
      cmocka_unit_test(first_rest_continuous_across_the_jump),
      cmocka_unit_test(costate_gradient_central),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
