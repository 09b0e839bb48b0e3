/*
 * pneu_optimal (src/fit/optimal.c): the one-switch time-optimal command AFE.
 *   - the double-integrator limit: with very large supply and exhaust ports (pressure dynamics
 *     far faster than the motion), a heavy carriage, no friction and an external force F, the
 *     accelerations are a+ = (S·Δp - F)/m and a- = (S·Δp + F)/m (Δp = p_м - p_a) and the optimal
 *     switch tends to x_F = X·a-/(a+ + a-) (X the rest position aimed at); the error shrinks
 *     with every doubling of the port diameter (measured 5.8, 1.8, 0.71, 0.43 mm for 10 to
 *     80 mm: the floor is the dead volumes' and the brake's share) and ends within 0.2 % of X;
 *     the time within 1 % of the textbook sqrt(2X(1/a+ + 1/a-));
 *   - the optimum is a minimum: F 1 mm earlier misses the accuracy, F 1 mm later takes longer;
 *   - BDF and RK45 agree on T_AFE within 1 ms;
 *   - bad input: target outside the stroke, accuracy <= 0, a drive too weak for the target;
 *   - the maximum principle, numerically: in the double-integrator limit the switching function
 *     from needle variations is negative before F and positive after, one sign change within
 *     3 needle widths of F (the needles nearest F lie 3 and 2 widths off) and no needle lowers J; on the reference drive the check runs and
 *     finds the sign change at F (within 3 needle widths) -- whether it holds elsewhere is reported, not
 *     asserted (docs/optimal.md §4: it fails near the end of the braking arc);
 *   - more switches (--switches 2, the brake time free): the command found is within the
 *     accuracy, no slower than the one-switch AFE it starts from (+1 ms: the start's extra arcs),
 *     reproduced by its own parameters (1e-9 s, runs without a trace), and a local minimum: moving any switch or the
 *     brake by 1 ms either way misses the accuracy or is not faster by more than 0.5 ms;
 *   - the trapezoid beside it: the structured tuning (the brake point D that rests at the aim for
 *     each slow-down point B, B scanned and refined over its whole range, then the close point C)
 *     agrees within 1 ms with the general tuner pneu_tune (NLopt COBYLA from 4 starts, B, D and C
 *     free together over the same whole admissible box x_init < B < D <= C <= L, not a capped
 *     one) asked for the same band edge (±0.9·ΔL), for 6 kg and 20 kg; both close the supply
 *     before the rest position, the tuned point is positioned (at rest, valves shut, within ±ΔL
 *     over the 0.5 s dwell), D 1 mm earlier misses the accuracy while D 1 mm later takes longer
 *     (or misses it).
 */
#include "pneudrive/pneudrive.h"
#include "test_util.h"

#include <stdlib.h>
#include <string.h>

static pneu_optimal_result *optimal(const pneu_params *p, double X, double dl) {
  pneu_optimal_options o = pneu_optimal_default_options();
  o.target = X;
  o.accuracy = dl;
  o.tune_abcde = 0;
  pneu_optimal_result *r = malloc(sizeof *r);
  assert_non_null(r);
  pneu_error err;
  if (pneu_optimal(p, &o, r, &err)) {
    print_error("%s\n", err.message);
    fail();
  }
  return r;
}

static void double_integrator(pneu_params *p, double d) {
  load_example(p, "afe.json");
  p->carriage.mass = 200;
  p->carriage.F_ext = 200;
  p->carriage.F_coulomb = p->carriage.F_static = p->carriage.k_visc = 0;
  p->valve.prop_supply.d = p->valve.prop_exhaust.d = d;
  p->valve.prop_supply.xi = p->valve.prop_exhaust.xi = 1;
  p->valve.brake_fill.d = 0.01;
  p->brake.k_t = 10;
  p->control.prop.deadband = 0;
  p->control.prop.step_rate = 1e6; /* full swing in 0.2 ms */
  p->sim.t_end = 4;
}

static void limit(void **state) {
  (void)state;
  const double X = 0.3, dl = 1e-4;
  pneu_params p;
  double_integrator(&p, 0.01);
  const double S = PNEU_PI * p.cylinder.bore * p.cylinder.bore / 4;
  const double dp = p.gas.p_supply - p.gas.p_atm, m = p.carriage.mass, F = p.carriage.F_ext;
  const double ap = (S * dp - F) / m, am = (S * dp + F) / m;
  const double Xa = X - 0.9 * dl; /* the rest position the search aims at */
  const double xF = Xa * am / (ap + am), T = sqrt(2 * Xa * (1 / ap + 1 / am));
  const double ds[] = {0.01, 0.02, 0.04, 0.08};
  double last = INFINITY;
  for (size_t i = 0; i < sizeof ds / sizeof ds[0]; ++i) {
    double_integrator(&p, ds[i]);
    pneu_optimal_result *r = optimal(&p, X, dl);
    const double e = fabs(r->x_switch - xF);
    print_message("port d = %g m: x_F = %.6f m (limit %.6f m, |diff| %.3g m), T = %.4f s "
                  "(limit %.4f s)\n", ds[i], r->x_switch, xF, e, r->afe.t_stop, T);
    assert_true(r->afe.feasible);
    assert_lt(e, last); /* converges as the ports grow */
    last = e;
    if (i + 1 == sizeof ds / sizeof ds[0]) {
      assert_close(r->x_switch, xF, 2e-3 * X);
      assert_close(r->afe.t_stop, T, 0.01 * T);
    }
    free(r);
  }
}

static void is_minimum(void **state) {
  (void)state;
  pneu_params p;
  load_example(&p, "afe.json");
  const double X = p.control.x_target, dl = 5e-4;
  pneu_optimal_result *r = optimal(&p, X, dl);
  assert_true(r->afe.feasible);
  pneu_params q = r->afe.params;
  pneu_sim *sim = NULL;
  pneu_error err;
  pneu_result a, b;
  assert_int_equal(pneu_sim_create(&sim, &q, &err), PNEU_OK);
  q.control.x_switch = r->x_switch - 1e-3;
  assert_int_equal(pneu_sim_set_params(sim, &q, &err), PNEU_OK);
  assert_int_equal(pneu_sim_run(sim, NULL, &a, &err), PNEU_OK);
  q.control.x_switch = r->x_switch + 1e-3;
  assert_int_equal(pneu_sim_set_params(sim, &q, &err), PNEU_OK);
  assert_int_equal(pneu_sim_run(sim, NULL, &b, &err), PNEU_OK);
  pneu_sim_destroy(sim);
  print_message("F %.5f m: T %.4f s, error %+.3f mm; F - 1 mm: error %+.3f mm; F + 1 mm: T %.4f "
                "s\n", r->x_switch, r->afe.t_stop, 1e3 * r->afe.error, 1e3 * (a.x_stop - X),
                b.t_stop);
  assert_true(!a.stopped || fabs(a.x_stop - X) > dl); /* earlier: misses the accuracy */
  assert_true(b.stopped);
  assert_lt(r->afe.t_stop, b.t_stop); /* later: takes longer */
  free(r);
}

static void solvers_agree(void **state) {
  (void)state;
  pneu_params p;
  load_example(&p, "afe.json");
  pneu_optimal_result *r1 = optimal(&p, p.control.x_target, 5e-4);
  p.sim.solver = PNEU_SOLVER_RK45;
  pneu_optimal_result *r2 = optimal(&p, p.control.x_target, 5e-4);
  print_message("T_AFE: bdf %.9f s, rk45 %.9f s\n", r1->afe.t_stop, r2->afe.t_stop);
  assert_close(r1->afe.t_stop, r2->afe.t_stop, 1e-3);
  free(r1);
  free(r2);
}

static void bad_input(void **state) {
  (void)state;
  pneu_params p;
  load_example(&p, "afe.json");
  pneu_optimal_options o = pneu_optimal_default_options();
  pneu_optimal_result *r = malloc(sizeof *r);
  assert_non_null(r);
  pneu_error err;
  o.target = 0.5; /* beyond the 0.4 m stroke */
  assert_int_equal(pneu_optimal(&p, &o, r, &err), PNEU_ERANGE);
  assert_non_null(strstr(err.message, "outside the stroke"));
  o.target = 0.3;
  o.accuracy = 0;
  assert_int_equal(pneu_optimal(&p, &o, r, &err), PNEU_ERANGE);
  o.accuracy = 5e-4;
  p.carriage.F_ext = 700; /* S·Δp = 627 N: the supply cannot move it */
  o.tune_abcde = 0;
  assert_int_equal(pneu_optimal(&p, &o, r, &err), PNEU_ECONSIST);
  assert_non_null(strstr(err.message, "cannot reach"));
  free(r);
}

static void maximum_principle(void **state) {
  (void)state;
  pneu_params p;
  double_integrator(&p, 0.08);
  pneu_optimal_result *r = optimal(&p, 0.3, 1e-4);
  const pneu_optimal_pmp *pm = &r->pmp;
  print_message("double integrator: %d needles, %d sign changes, first at %.4f s (F %.4f s), %d "
                "violations\n", pm->n, pm->sign_changes, pm->t_change, r->afe.t_switch,
                pm->violations);
  assert_int_equal(pm->n, PNEU_PMP_POINTS);
  assert_int_equal(pm->violations, 0);
  assert_int_equal(pm->sign_changes, 1);
  /* between the last needle before F (3 eps before) and the first after (2 eps after) */
  assert_close(pm->t_change, r->afe.t_switch, 3 * pm->eps);
  assert_true(pm->holds);
  free(r);
  load_example(&p, "afe.json");
  r = optimal(&p, p.control.x_target, 5e-4);
  print_message("afe.json: %d needles, %d sign changes, first at %.4f s (F %.4f s), %d "
                "violations\n", r->pmp.n, r->pmp.sign_changes, r->pmp.t_change, r->afe.t_switch,
                r->pmp.violations);
  assert_int_equal(r->pmp.n, PNEU_PMP_POINTS);
  assert_true(r->pmp.sign_changes >= 1);
  assert_close(r->pmp.t_change, r->afe.t_switch, 3 * r->pmp.eps);
  free(r);
}

static void more_switches(void **state) {
  (void)state;
  pneu_params p;
  load_example(&p, "afe.json");
  pneu_optimal_options o = pneu_optimal_default_options();
  o.switches = 2;
  o.tune_abcde = 0;
  pneu_optimal_result *r = malloc(sizeof *r);
  assert_non_null(r);
  pneu_error err;
  if (pneu_optimal(&p, &o, r, &err)) {
    print_error("%s\n", err.message);
    fail();
  }
  const pneu_optimal_cycle *m = &r->multi;
  print_message("2 switches: %.4f s, %.4f s, brake %.4f s: T %.4f s (one switch %.4f s), error "
                "%+.3f mm, %d runs\n", r->t_switches[0], r->t_switches[1], r->t_brake, m->t_stop,
                r->afe.t_stop, 1e3 * m->error, r->multi_evals);
  assert_true(m->feasible);
  assert_lt(m->t_stop, r->afe.t_stop + 1e-3);
  assert_lt(r->t_switches[0], r->t_switches[1]);
  pneu_result a;
  pneu_sim *sim = NULL;
  assert_int_equal(pneu_sim_create(&sim, &m->params, &err), PNEU_OK);
  assert_int_equal(pneu_sim_run(sim, NULL, &a, &err), PNEU_OK);
  assert_close(a.t_stop, m->t_stop, 1e-9);
  /* the local minimum */
  for (int k = 0; k < 3; ++k)
    for (int s = -1; s <= 1; s += 2) {
      pneu_params q = m->params;
      if (k < 2) {
        q.control.profile.x[k + 1] += s * 1e-3;
        if (k == 1 && q.control.t_brake < q.control.profile.x[2]) continue;
      } else {
        q.control.t_brake += s * 1e-3;
      }
      pneu_result b;
      if (pneu_sim_set_params(sim, &q, &err) || pneu_sim_run(sim, NULL, &b, &err)) continue;
      const int within = b.stopped && fabs(b.x_stop - r->target) <= o.accuracy;
      print_message("  %s %+d ms: T %.4f s, error %+.3f mm\n", k < 2 ? "switch" : "brake", s,
                    b.t_stop, 1e3 * (b.x_stop - r->target));
      assert_true(!within || b.t_stop > m->t_stop - 5e-4);
    }
  pneu_sim_destroy(sim);
  free(r);
}

/* mass: the carriage's (0: the example's 6 kg, B at its bound; 20 kg: with B at its bound even
 * the earliest D overshoots the band, so golden section finds B inside) */
static void abcde_tuned(double mass) {
  pneu_params p;
  load_example(&p, "afe.json");
  if (mass > 0) p.carriage.mass = mass;
  const double X = p.control.x_target, dl = 5e-4;
  pneu_optimal_options o = pneu_optimal_default_options();
  o.pmp = 0;
  pneu_optimal_result *r = malloc(sizeof *r);
  pneu_tune_result *t = malloc(sizeof *t);
  assert_non_null(r);
  assert_non_null(t);
  pneu_error err;
  if (pneu_optimal(&p, &o, r, &err)) {
    print_error("%s\n", err.message);
    fail();
  }
  const pneu_optimal_cycle *a = &r->abcde;
  /* the general tuner on the same problem over the same, whole admissible box: B, D and the
   * close point C free together (x_init < B < D <= C <= L; a point outside the order fails
   * validation and counts as infeasible) */
  pneu_params b = a->params;
  const double lo = fmax(0.2 * X, b.carriage.x_init + 0.01);
  pneu_fit_free fr[3] = {{"control.x_slow", lo, X - 0.001, ""},
                         {"control.x_brake", lo, X + 0.002, ""},
                         {"control.x_close", lo, b.cylinder.stroke, ""}};
  b.control.x_slow = X - 0.05;
  b.control.x_brake = b.control.x_close = X - 0.01;
  pneu_tune_options to = pneu_tune_default_options();
  to.accuracy = 0.9 * dl;
  assert_int_equal(pneu_tune(&b, fr, 3, &to, NULL, NULL, t, &err), PNEU_OK);
  print_message("ABCDE, %g kg: structured B %.2f mm, D %.3f mm, C %.3f mm, T %.5f s, error "
                "%+.3f mm, %d runs; pneu_tune B %.2f mm, D %.3f mm, C %.3f mm, T %.5f s, %d "
                "runs\n",
                p.carriage.mass, 1e3 * a->params.control.x_slow, 1e3 * a->params.control.x_brake,
                1e3 * a->params.control.x_close, a->t_stop, 1e3 * a->error, r->abcde_evals,
                1e3 * t->tuned.control.x_slow, 1e3 * t->tuned.control.x_brake,
                1e3 * t->tuned.control.x_close, t->t_stop, t->evals);
  assert_true(a->feasible);
  assert_true(fabs(a->error) <= dl);
  /* the air's energy: the isothermal work, below the adiabatic compressor's for the same air */
  const pneu_gas *g = &a->params.gas;
  const double ratio = g->p_supply / g->p_atm,
               w_ad = a->air_kg * g->k / (g->k - 1) * g->R * g->T_supply *
                      (pow(ratio, (g->k - 1) / g->k) - 1);
  assert_true(a->energy_J > 0.0 && a->energy_J < w_ad);
  assert_rel(a->energy_J, a->air_kg * g->R * g->T_supply * log(ratio), 1e-12);
  assert_true(t->feasible);
  assert_close(a->t_stop, t->t_stop, 1e-3);
  /* neither closes beyond the rest position: the supply is shut before the stop */
  assert_true(a->params.control.x_close <= X + a->error + 1e-12);
  assert_true(t->tuned.control.x_close <= X + t->error + 1e-12);
  /* D is the earliest brake point within the band */
  pneu_sim *sim = NULL;
  pneu_result e, l;
  pneu_params q = a->params;
  assert_int_equal(pneu_sim_create(&sim, &q, &err), PNEU_OK);
  const double delta = a->params.control.x_close - a->params.control.x_brake; /* C keeps it */
  q.control.x_brake = a->params.control.x_brake - 1e-3;
  q.control.x_close = q.control.x_brake + delta;
  assert_int_equal(pneu_sim_set_params(sim, &q, &err), PNEU_OK);
  assert_int_equal(pneu_sim_run(sim, NULL, &e, &err), PNEU_OK);
  q.control.x_brake = a->params.control.x_brake + 1e-3;
  q.control.x_close = q.control.x_brake + delta;
  assert_int_equal(pneu_sim_set_params(sim, &q, &err), PNEU_OK);
  assert_int_equal(pneu_sim_run(sim, NULL, &l, &err), PNEU_OK);
  /* the tuned point itself is positioned: at rest with the valves shut, held over the dwell */
  pneu_result h;
  assert_true(a->params.control.dwell >= 0.5);
  assert_int_equal(pneu_sim_set_params(sim, &a->params, &err), PNEU_OK);
  assert_int_equal(pneu_sim_run(sim, NULL, &h, &err), PNEU_OK);
  pneu_sim_destroy(sim);
  assert_true(h.positioned && h.valves_final && pneu_result_within(&h, dl));
  assert_true(h.t_end >= h.t_stop + 0.5 - 1e-12);
  assert_true(!pneu_result_within(&e, dl));
  assert_true(!pneu_result_within(&l, dl) || l.t_stop > a->t_stop);
  free(t);
  free(r);
}

static void abcde_tuning(void **state) {
  (void)state;
  abcde_tuned(0);
  abcde_tuned(20);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(limit), cmocka_unit_test(is_minimum), cmocka_unit_test(solvers_agree),
      cmocka_unit_test(bad_input), cmocka_unit_test(more_switches),
      cmocka_unit_test(maximum_principle), cmocka_unit_test(abcde_tuning),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
