/*
 * The end of a cycle is the carriage positioned (issue 25): at rest braked with every valve in
 * its final state, and within ±control.accuracy of the target over control.dwell after the stop
 * (pneu_result.positioned, valves_final, error_held, t_left_band; src/solve/sim.c).
 *   - the dwell only appends: with the default dwell the trace of each article file, with both
 *     solvers at the golden tolerances, is identical (bit for bit) to the one without a dwell
 *     at every row up to the stop and at every event up to the stop, t_stop and x_stop equal,
 *     and the run goes on to t_stop + dwell;
 *   - a trapezoid whose close point lies beyond its rest position (the tuned point of the old
 *     docs/optimal.md: B 332.0, D 354.1, C 373 mm) is not positioned: its valves are not final
 *     (the supply open), P1 climbs towards the supply pressure, the carriage slides on in +x,
 *     and t_left_band is where |x - X| crosses ΔL between the trace's rows (the row before is
 *     inside, the row after outside);
 *   - a trapezoid tuned with C at D (supply and drain shut with the brake) holds: positioned,
 *     x unchanged over a 3 s dwell;
 *   - the dwell's features (final.positioned, final.t_left_band_s, final.error_held_m) and the
 *     robust summary count the creeping drive as not within though it rests within the band;
 *   - every tuned or optimal point given in docs/optimal.md and docs/robust.md, on the nominal
 *     drive of its page, is positioned over the default dwell (0.5 s), and still at 3 s;
 *   - a run without a trace (which steps through the dwell and interpolates the output
 *     instants) samples the dwell as a traced run does: the same held error, exit from the band
 *     and end state within 1e-9 m (the times within 1e-8 s), with events in the dwell or none.
 */
#include "pneudrive/pneudrive.h"
#include "test_util.h"

#include <stdlib.h>
#include <string.h>

static void run_dw(pneu_params *p, double dwell, pneu_trace *tr, pneu_result *r) {
  p->control.dwell = dwell;
  run_cycle(p, tr, r);
}

static void appends_only_one(const char *example, pneu_solver solver) {
  pneu_params p;
  load_example(&p, example);
  p.sim.solver = solver;
  p.sim.rtol = p.sim.atol = 1e-10;
  pneu_params q = p;
  const double dwell = p.control.dwell;
  assert_true(dwell >= 0.5);
  pneu_trace a, b;
  pneu_result ra, rb;
  run_dw(&p, 0.0, &a, &ra);
  run_dw(&q, dwell, &b, &rb);
  assert_true(ra.stopped && rb.stopped);
  assert_true(ra.t_stop == rb.t_stop && ra.x_stop == rb.x_stop);
  assert_true(b.rows > a.rows);
  size_t n = 0;
  for (size_t i = 0; i < a.rows; ++i) {
    const double *x = pneu_trace_row(&a, i), *y = pneu_trace_row(&b, i);
    if (x[PNEU_COL_TIME] > ra.t_stop) break;
    assert_memory_equal(x, y, (size_t)pneu_trace_ncols(&a) * sizeof *x);
    ++n;
  }
  assert_true(n > 100);
  for (size_t i = 0; i < a.nevents && a.events[i].t <= ra.t_stop; ++i) {
    assert_true(a.events[i].t == b.events[i].t && a.events[i].kind == b.events[i].kind);
    assert_string_equal(a.events[i].what, b.events[i].what);
  }
  assert_close(pneu_trace_row(&b, b.rows - 1)[PNEU_COL_TIME], rb.t_stop + dwell, 1e-12);
  assert_close(rb.t_end, rb.t_stop + dwell, 1e-12);
  print_message("%s %s: %zu rows identical up to the stop at %.4f s; %zu rows without the dwell, "
                "%zu with\n", example, pneu_solver_name(solver), n, ra.t_stop, a.rows, b.rows);
  pneu_trace_free(&a);
  pneu_trace_free(&b);
}

static void dwell_appends_only(void **state) {
  (void)state;
  appends_only_one("paper.json", PNEU_SOLVER_BDF);
  appends_only_one("paper.json", PNEU_SOLVER_RK45);
  appends_only_one("paper_circuit.json", PNEU_SOLVER_BDF);
  appends_only_one("paper_circuit.json", PNEU_SOLVER_RK45);
}

static void trapezoid(pneu_params *p, double x_close) {
  load_example(p, "paper.json");
  p->control.x_slow = 0.332;
  p->control.x_brake = 0.354096137;
  p->control.x_close = x_close;
}

static void open_supply_creeps(void **state) {
  (void)state;
  pneu_params p;
  trapezoid(&p, 0.373);
  pneu_trace tr;
  pneu_result r;
  run_dw(&p, 3.0, &tr, &r);
  const double X = p.control.x_target, dl = p.control.accuracy;
  assert_true(r.stopped);
  assert_true(fabs(r.error) <= dl); /* it does rest inside the band ... */
  assert_false(r.valves_final);     /* ... with the supply open */
  assert_false(r.positioned);
  assert_false(pneu_result_within(&r, dl));
  assert_true(isnan(pneu_result_held_error(&r)));
  assert_true(r.error_held > dl && r.x_end > r.x_stop); /* pushed on in +x */
  assert_close(r.error_held, r.x_end - X, 1e-12);      /* the slide does not come back */
  const double *last = pneu_trace_row(&tr, tr.rows - 1);
  assert_rel(last[PNEU_COL_P1], p.gas.p_supply, 0.02);
  /* the exit between two rows: inside before, outside after */
  assert_true(r.t_left_band > r.t_stop && r.t_left_band < r.t_end);
  size_t k = 0;
  while (k < tr.rows && pneu_trace_row(&tr, k)[PNEU_COL_TIME] < r.t_left_band) ++k;
  assert_true(k > 0 && k < tr.rows);
  assert_true(fabs(pneu_trace_row(&tr, k - 1)[PNEU_COL_X] - X) <= dl);
  assert_true(fabs(pneu_trace_row(&tr, k)[PNEU_COL_X] - X) >= dl);
  assert_true(pneu_trace_row(&tr, k)[PNEU_COL_TIME] - pneu_trace_row(&tr, k - 1)[PNEU_COL_TIME] <=
              p.sim.dt_out + 1e-12);
  /* the features say so */
  double v;
  int present;
  assert_int_equal(pneu_fit_feature("final.positioned", &tr, &r, &v, &present), PNEU_OK);
  assert_true(present && v == 0.0);
  assert_int_equal(pneu_fit_feature("final.t_left_band_s", &tr, &r, &v, &present), PNEU_OK);
  assert_true(present && v == r.t_left_band);
  assert_int_equal(pneu_fit_feature("final.error_held_m", &tr, &r, &v, &present), PNEU_OK);
  assert_true(present && v == r.error_held);
  print_message("C beyond the stop: at rest %.4f s at %+.3f mm, out of the band at %.4f s, "
                "%+.3f mm after 3 s, P1 %.3f bar\n", r.t_stop, 1e3 * r.error, r.t_left_band,
                1e3 * r.error_held, 1e-5 * last[PNEU_COL_P1]);
  pneu_trace_free(&tr);
}

static void closed_supply_holds(void **state) {
  (void)state;
  pneu_params p;
  load_example(&p, "paper.json"); /* a trapezoid tuned with C at D (pneu_tune, B, D, C free) */
  p.control.x_slow = 0.342614;
  p.control.x_brake = 0.347846;
  p.control.x_close = 0.347848;
  pneu_trace tr;
  pneu_result r;
  run_dw(&p, 3.0, &tr, &r);
  assert_true(r.stopped && r.valves_final);
  assert_true(fabs(r.error) <= p.control.accuracy);
  assert_true(r.positioned);
  assert_true(isnan(r.t_left_band));
  assert_close(r.x_end, r.x_stop, 1e-12); /* sealed and braked: it does not move in 3 s */
  assert_close(r.error_held, r.error, 1e-12);
  assert_close(r.t_end, r.t_stop + 3.0, 1e-12);
  double v;
  int present;
  assert_int_equal(pneu_fit_feature("final.positioned", &tr, &r, &v, &present), PNEU_OK);
  assert_true(present && v == 1.0);
  assert_int_equal(pneu_fit_feature("final.t_left_band_s", &tr, &r, &v, &present), PNEU_OK);
  assert_false(present);
  pneu_trace_free(&tr);
}

static void summary_counts_creep(void **state) {
  (void)state;
  pneu_params p;
  trapezoid(&p, 0.373);
  pneu_sweep_point pts[4];
  memset(pts, 0, sizeof pts);
  pneu_error err;
  pneu_sim *sim = NULL;
  assert_int_equal(pneu_sim_create(&sim, &p, &err), PNEU_OK);
  /* the creeping trapezoid with and without a dwell; the sealed one of closed_supply_holds */
  const double xs[4] = {0.332, 0.332, 0.342614, 0.342614};
  const double xb[4] = {0.354096137, 0.354096137, 0.347846, 0.347846};
  const double xc[4] = {0.373, 0.373, 0.347848, 0.347848};
  const double dw[4] = {0.5, 0.0, 0.5, 0.0};
  int within = 0;
  for (int i = 0; i < 4; ++i) {
    p.control.x_slow = xs[i];
    p.control.x_brake = xb[i];
    p.control.x_close = xc[i];
    p.control.dwell = dw[i];
    pts[i].value[0] = i;
    assert_int_equal(pneu_sim_set_params(sim, &p, &err), PNEU_OK);
    assert_int_equal(pneu_sim_run(sim, NULL, &pts[i].res, &err), PNEU_OK);
    within += pneu_result_within(&pts[i].res, p.control.accuracy);
  }
  pneu_sim_destroy(sim);
  /* the open supply is not within with or without a dwell: no dwell proves it stays */
  assert_false(pneu_result_within(&pts[0].res, p.control.accuracy));
  assert_false(pneu_result_within(&pts[1].res, p.control.accuracy));
  assert_true(pts[0].res.t_end > pts[1].res.t_end);
  assert_int_equal(within, 2); /* the sealed one, with and without a dwell */
  pneu_robust_summary s;
  assert_int_equal(pneu_robust_summarise(pts, 4, 1, p.control.accuracy, &s, &err), PNEU_OK);
  assert_int_equal(s.at_rest, 4);
  assert_int_equal((int)s.within, within);
  const pneu_sweep_summary sw = pneu_sweep_summarise(pts, 4, p.control.accuracy);
  assert_int_equal((int)sw.within, within);
}

/* A run without a trace steps through the dwell and reads x at the output instants from the
 * integrator's interpolant (src/solve/sim.c, dwell_instant); a traced run stops at each instant.
 * Both sample the same instants: the held error, the exit from the band and the end state agree, for a drive that creeps on with its supply open (no event in the dwell) and
 * for a brake too weak to hold (k_t 0.1: the carriage slips, stops and sticks again, events in
 * the dwell), with both solvers. The two runs locate the cycle's events on different intervals
 * (the traced one splits them at the output instants), so they agree within the root finder's
 * tolerance and its effect at rtol 1e-10, not to the bit. */
static void untraced_dwell_one(pneu_params *p, const char *what) {
  for (int solver = 0; solver < 2; ++solver) {
    p->sim.solver = solver ? PNEU_SOLVER_RK45 : PNEU_SOLVER_BDF;
    p->sim.rtol = p->sim.atol = 1e-10;
    pneu_trace tr;
    pneu_result a, b;
    run_cycle(p, &tr, &a);
    pneu_error err;
    pneu_sim *sim = NULL;
    assert_int_equal(pneu_sim_create(&sim, p, &err), PNEU_OK);
    assert_int_equal(pneu_sim_run(sim, NULL, &b, &err), PNEU_OK);
    pneu_sim_destroy(sim);
    assert_true(a.stopped && b.stopped);
    assert_true(fabs(a.error_held) > 2.0 * fabs(a.error)); /* it moves in the dwell */
    assert_close(b.t_stop, a.t_stop, 1e-8);
    assert_close(b.error_held, a.error_held, 1e-9);
    assert_close(b.x_end, a.x_end, 1e-9);
    assert_close(b.t_end, a.t_end, 1e-8);
    assert_int_equal(isnan(b.t_left_band), isnan(a.t_left_band));
    if (!isnan(a.t_left_band)) assert_close(b.t_left_band, a.t_left_band, 1e-8);
    assert_int_equal(b.positioned, a.positioned);
    print_message("%s, %s: stop %.3g s apart, held error %+.6f mm (%+.3g m apart), left "
                  "the band at %.6f s (%.3g s apart), %ld events\n",
                  what, pneu_solver_name(p->sim.solver), b.t_stop - a.t_stop, 1e3 * a.error_held,
                  b.error_held - a.error_held, a.t_left_band, b.t_left_band - a.t_left_band,
                  b.stats.events);
    pneu_trace_free(&tr);
  }
}

static void untraced_dwell_samples(void **state) {
  (void)state;
  pneu_params p;
  trapezoid(&p, 0.373);
  p.control.dwell = 1.0;
  untraced_dwell_one(&p, "open supply, creeping");
  load_example(&p, "paper.json");
  p.brake.k_t = 0.1;
  untraced_dwell_one(&p, "weak brake, slipping");
}

static void set_real(pneu_params *p, const char *key, double v) {
  const pneu_param_info *in = pneu_param_find(key);
  assert_non_null(in);
  *(double *)pneu_param_ptr(p, in) = v;
}

/* A point of the docs: its example and its keys, as the pages' commands set them. */
typedef struct doc_point {
  const char *what, *example;
  const char *key[6];
  double value[6];
} doc_point;

static void documented_points_positioned(void **state) {
  (void)state;
  static const doc_point pts[] = {
      {"optimal.md: tuned ABCDE", "paper.json",
       {"control.x_slow", "control.x_brake", "control.x_close"},
       {0.342492873, 0.348005472, 0.348005472}},
      {"optimal.md: AFE", "afe.json", {"control.x_switch"}, {0.341575859}},
      {"robust.md: the article's points, C at D", "paper.json", {"control.x_close"}, {0.363}},
      {"robust.md: tuned on the nominal drive", "paper.json",
       {"control.x_slow", "control.x_brake", "control.x_close"}, {0.342188, 0.348102, 0.348106}},
      {"robust.md: robust, 0.5 mm", "paper.json",
       {"control.x_slow", "control.x_brake", "control.x_close"}, {0.310114, 0.362672, 0.36293}},
      {"robust.md: robust, 0.45 mm", "paper.json",
       {"control.x_slow", "control.x_brake", "control.x_close"}, {0.310002, 0.362637, 0.362895}},
      {"optimal.md §2a: tuned ABCDE, stepper Р2", "paper.json",
       {"control.valve.r2", "control.x_slow", "control.x_brake", "control.x_close"},
       {PNEU_R2_STEPPER, 0.334162336, 0.347360837, 0.347360837}},
      {"optimal.md §2a: tuned ABCDE, solenoid Р2, 10 ms", "paper.json",
       {"control.valve.delay", "control.x_slow", "control.x_brake", "control.x_close"},
       {0.010, 0.33471499, 0.340310928, 0.340310928}},
      {"optimal.md §2a: tuned ABCDE, stepper Р2, 10 ms", "paper.json",
       {"control.valve.r2", "control.valve.delay", "control.x_slow", "control.x_brake",
        "control.x_close"},
       {PNEU_R2_STEPPER, 0.010, 0.335772615, 0.340331677, 0.340331677}},
      {"optimal.md §2a: AFE, 10 ms", "afe.json", {"control.valve.delay", "control.x_switch"},
       {0.010, 0.345445434}},
      {"robust.md: feedback, default gains", "paper.json", {"control.strategy"}, {3}},
      {"robust.md: feedback, robust gains", "paper.json",
       {"control.strategy", "control.fb.decel", "control.fb.creep", "control.fb.brake_time"},
       {3, 19.262, 0.0261225, 0.00926473}},
  };
  for (size_t i = 0; i < sizeof pts / sizeof pts[0]; ++i) {
    for (int dw = 0; dw < 2; ++dw) {
      pneu_params p;
      load_example(&p, pts[i].example);
      for (int k = 0; k < 6 && pts[i].key[k]; ++k) {
        if (strcmp(pts[i].key[k], "control.strategy") == 0)
          p.control.strategy = (pneu_strategy)(int)pts[i].value[k];
        else if (strcmp(pts[i].key[k], "control.valve.r2") == 0)
          p.control.valve.r2 = (int)pts[i].value[k];
        else
          set_real(&p, pts[i].key[k], pts[i].value[k]);
      }
      if (dw) p.control.dwell = 3.0;
      assert_true(p.control.dwell >= 0.5);
      pneu_trace tr;
      pneu_result r;
      run_cycle(&p, &tr, &r);
      if (!r.positioned)
        print_error("%s: not positioned over %.1f s (valves final %d, worst %+.3f mm)\n",
                    pts[i].what, p.control.dwell, r.valves_final, 1e3 * r.error_held);
      assert_true(r.positioned);
      assert_true(fabs(r.error_held) <= p.control.accuracy);
      pneu_trace_free(&tr);
    }
  }
}

static void documented_multi_switch_positioned(void **state) {
  (void)state;
  pneu_params p; /* docs/optimal.md §2: the two-switch command with the brake time */
  load_example(&p, "afe.json");
  p.control.strategy = PNEU_STRATEGY_PROFILE;
  p.control.profile.n = 3;
  const double tx[3] = {0.0, 0.420157316, 0.434054815}, uy[3] = {1, -1, 1};
  for (int i = 0; i < 3; ++i) p.control.profile.x[i] = tx[i], p.control.profile.y[i] = uy[i];
  p.control.t_brake = 0.434154815;
  pneu_trace tr;
  pneu_result r;
  run_cycle(&p, &tr, &r);
  assert_true(r.positioned);
  assert_true(fabs(r.error_held) <= p.control.accuracy);
  pneu_trace_free(&tr);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(dwell_appends_only), cmocka_unit_test(open_supply_creeps),
      cmocka_unit_test(closed_supply_holds), cmocka_unit_test(summary_counts_creep),
      cmocka_unit_test(documented_points_positioned), cmocka_unit_test(untraced_dwell_samples),
      cmocka_unit_test(documented_multi_switch_positioned)};
  return cmocka_run_group_tests(tests, NULL, NULL);
}
