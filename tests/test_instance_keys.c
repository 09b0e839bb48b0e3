/*
 * An instance's own parameters are keys of every study (issue 23, item 1): netlist.NAME.KEY
 * (pneu_param_lookup) resolves to the fragment entry of component NAME's type with its unit,
 * range and default, at the field the engine reads for NAME, and fit, tune, sweep and robust
 * take it as they take a key of the table. Facts, on tests/data/inline_params.json (the
 * reference drive's mufflers inline, ISO 6358, and a third muffler g3 on chamber 2's exhaust
 * E2 that pneu_params has no field for):
 *   - netlist.g3.C is g3's own C (the address the engine reads), in m^3/(s.Pa), with the
 *     fragment's range; netlist.g3.params.C is the same; unknown names, keys, or no parameters
 *     give 0; of a component that reads a group (paper_mufflers.json) the group's field;
 *   - a sweep of netlist.g3.C: a larger exhaust conductance empties chamber 2 faster, so the
 *     cycle time at rest falls strictly with C (5 points, 0.2 to 2 l/(s.bar));
 *   - fit recovers g3's C from the cycle time it gives (a perturbed start, within 1 %);
 *   - tune, with C free and the error held within the accuracy everywhere (the sweep's, the
 *     valves closed at the brake point), ends at the upper bound (relative 1e-3), the sweep's
 *     fastest cycle within the slope there (5e-5 s);
 *   - robust over netlist.g3.C: every sample's value inside its bounds, and the cycle the one
 *     the --set of that value gives (bit for bit; so is a sweep's point);
 *   - a key given twice under two names (netlist.muffler1.d and valve.muffler1.d, one field)
 *     is refused;
 *   - valve.supply.d where supply carries its own parameters reaches the instance, never the
 *     field nothing reads (group_key_reaches_own).
 */
#include "pneudrive/pneudrive.h"
#include "test_util.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static void load_data(pneu_params *p, const char *name) {
  pneu_error err;
  char path[512];
  snprintf(path, sizeof path, "%s/tests/data/%s", PNEU_SOURCE_DIR, name);
  pneu_params_default(p);
  if (pneu_params_load_file(p, path, &err)) fail_msg("%s", err.message);
}

static const pneu_component_def *comp(const pneu_params *p, const char *name) {
  for (int i = 0; i < p->netlist.n; ++i)
    if (strcmp(p->netlist.c[i].name, name) == 0) return &p->netlist.c[i];
  fail_msg("no component %s", name);
  return NULL;
}

static void lookup(void **state) {
  (void)state;
  pneu_params p;
  load_data(&p, "inline_params.json");
  pneu_param_info in, in2;
  assert_int_equal(pneu_param_lookup(&p, "netlist.g3.C", &in), 1);
  assert_int_equal(in.kind, PNEU_PARAM_REAL);
  assert_string_equal(in.unit, "m^3/(s.Pa)");
  assert_string_equal(in.key, "netlist.g3.C");
  assert_true(in.min == 0 && in.max == 1e-5 && (in.range_flags & PNEU_RANGE_MIN_OPEN));
  assert_ptr_equal(pneu_param_ptr(&p, &in), &comp(&p, "g3")->own_params.restriction.C);
  assert_int_equal(pneu_param_lookup(&p, "netlist.g3.params.C", &in2), 1);
  assert_int_equal(in2.offset, in.offset);
  assert_int_equal(pneu_param_lookup(&p, "netlist.g3.law", &in2), 1);
  assert_int_equal(in2.kind, PNEU_PARAM_ENUM);
  assert_int_equal(pneu_param_lookup(&p, "netlist.nope.C", &in2), 0);
  assert_int_equal(pneu_param_lookup(&p, "netlist.g3.nope", &in2), 0);
  assert_int_equal(pneu_param_lookup(&p, "netlist.g3", &in2), 0);
  assert_int_equal(pneu_param_lookup(NULL, "netlist.g3.C", &in2), 0);
  /* a key of the table as pneu_param_find has it */
  assert_int_equal(pneu_param_lookup(&p, "carriage.mass", &in2), 1);
  assert_int_equal(in2.offset, pneu_param_find("carriage.mass")->offset);
  /* a component of an old group (valve.muffler1, no field of pneu_params any more: its own);
   * the old group's key is that component's */
  pneu_params q;
  load_example(&q, "paper_mufflers.json");
  assert_true(comp(&q, "muffler1")->own);
  assert_int_equal(pneu_param_lookup(&q, "netlist.muffler1.d", &in2), 1);
  assert_ptr_equal(pneu_param_ptr(&q, &in2), &comp(&q, "muffler1")->own_params.restriction.d);
  assert_int_equal(pneu_param_lookup(&q, "valve.muffler1.d", &in), 1);
  assert_int_equal(in.offset, in2.offset);
  pneu_fit_free fr[2];
  pneu_error err;
  assert_int_equal(pneu_fit_parse_free_in(&q, "netlist.muffler1.d:4mm:10mm", &fr[0], &err), PNEU_OK);
  assert_string_equal(fr[0].unit, "m");
  assert_int_equal(pneu_fit_parse_free_in(&q, "valve.muffler1.d:4mm:10mm", &fr[1], &err), PNEU_OK);
  pneu_tune_options opt = pneu_tune_default_options();
  pneu_tune_result *res = malloc(sizeof *res);
  assert_non_null(res);
  assert_int_equal(pneu_tune(&q, fr, 2, &opt, NULL, NULL, res, &err), PNEU_EKEY);
  assert_non_null(strstr(err.message, "given twice"));
  free(res);
  /* the static parse does not know it; the parse in p does, with the fragment's unit */
  assert_int_equal(pneu_fit_parse_free("netlist.g3.C:1e-9:2e-8", &fr[0], &err), PNEU_EKEY);
  assert_int_equal(pneu_fit_parse_free_in(&p, "netlist.g3.C:0.2 l/(s.bar):2 l/(s.bar)", &fr[0],
                                          &err), PNEU_OK);
  assert_rel(fr[0].lo, 0.2e-8, 1e-12);
  assert_rel(fr[0].hi, 2e-8, 1e-12);
  assert_int_equal(pneu_fit_parse_free_in(&p, "netlist.g3.C:0:1", &fr[0], &err), PNEU_ERANGE);
}

enum { NPTS = 5 };

/* The cycle of p as a study runs it: no trace. */
static pneu_result cycle(const pneu_params *p) {
  pneu_error err;
  pneu_sim *s = NULL;
  pneu_result r;
  memset(&r, 0, sizeof r);
  if (pneu_sim_create(&s, p, &err) || pneu_sim_run(s, NULL, &r, &err)) {
    pneu_sim_destroy(s);
    fail_msg("%s", err.message);
  }
  pneu_sim_destroy(s);
  return r;
}

/* The sweep of netlist.g3.C over [0.2, 2] l/(s.bar). */
static void sweep_g3(const pneu_params *p, pneu_sweep_point *pt) {
  pneu_error err;
  pneu_sweep_axis ax;
  assert_int_equal(pneu_fit_parse_free_in(p, "netlist.g3.C:0.2e-8:2e-8", &ax.range, &err), PNEU_OK);
  ax.n = NPTS;
  pneu_sweep_options opt = pneu_sweep_default_options();
  opt.jobs = 1;
  if (pneu_sweep_run(p, &ax, 1, &opt, pt, &err)) fail_msg("%s", err.message);
}

static void sweep_monotonic(void **state) {
  (void)state;
  pneu_params p;
  load_data(&p, "inline_params.json");
  pneu_sweep_point pt[NPTS];
  sweep_g3(&p, pt);
  for (int i = 0; i < NPTS; ++i) {
    assert_int_equal(pt[i].status, PNEU_OK);
    assert_true(pt[i].res.stopped);
    assert_rel(pt[i].value[0], 0.2e-8 + i * (1.8e-8 / (NPTS - 1)), 1e-12);
    if (i) assert_true(pt[i].res.t_stop < pt[i - 1].res.t_stop - 1e-4);
  }
  /* the point's cycle is the one of the file with g3's C set to its value */
  pneu_params q = p;
  pneu_error err;
  char set[64];
  snprintf(set, sizeof set, "netlist.g3.C=%.17g", pt[2].value[0]);
  assert_int_equal(pneu_params_set(&q, set, &err), PNEU_OK);
  const pneu_result r = cycle(&q);
  assert_true(r.t_stop == pt[2].res.t_stop);
}

static void fit_recovers(void **state) {
  (void)state;
  pneu_params truth;
  load_data(&truth, "inline_params.json");
  pneu_error err;
  assert_int_equal(pneu_params_set(&truth, "netlist.g3.C=0.9e-8", &err), PNEU_OK);
  pneu_trace tr;
  pneu_result r;
  run_cycle(&truth, &tr, &r);
  pneu_trace_free(&tr);
  assert_true(r.stopped);
  pneu_params start = truth;
  assert_int_equal(pneu_params_set(&start, "netlist.g3.C=0.5e-8", &err), PNEU_OK);
  pneu_fit_free fr;
  assert_int_equal(pneu_fit_parse_free_in(&start, "netlist.g3.C:0.2e-8:2e-8", &fr, &err), PNEU_OK);
  pneu_fit_target tg = {"final.t_stop_s", r.t_stop, 1e-5};
  pneu_fit_options opt = pneu_fit_default_options();
  opt.starts = 1;
  pneu_fit_result *res = malloc(sizeof *res);
  assert_non_null(res);
  if (pneu_fit(&start, &fr, 1, &tg, 1, NULL, &opt, NULL, NULL, res, &err)) fail_msg("%s", err.message);
  assert_rel(res->x0[0], 0.5e-8, 1e-12);
  assert_rel(res->x[0], 0.9e-8, 0.01);
  assert_rel(comp(&res->fitted, "g3")->own_params.restriction.C, res->x[0], 1e-15);
  free(res);
}

static void tune_to_bound(void **state) {
  (void)state;
  pneu_params p;
  load_data(&p, "inline_params.json");
  pneu_error err;
  /* the supply and drain close at the brake point, before the rest (else no cycle is
   * positioned: the valves are not final at the stop) */
  assert_int_equal(pneu_params_set(&p, "control.x_close=363mm", &err), PNEU_OK);
  pneu_sweep_point pt[NPTS];
  sweep_g3(&p, pt);
  for (int i = 0; i < NPTS; ++i)
    assert_true(pt[i].res.valves_final && fabs(pt[i].res.error_held) < 0.5e-3);
  pneu_fit_free fr;
  assert_int_equal(pneu_fit_parse_free_in(&p, "netlist.g3.C:0.2e-8:2e-8", &fr, &err), PNEU_OK);
  pneu_tune_options opt = pneu_tune_default_options();
  opt.starts = 1;
  opt.max_evals = 40;
  pneu_tune_result *res = malloc(sizeof *res);
  assert_non_null(res);
  if (pneu_tune(&p, &fr, 1, &opt, NULL, NULL, res, &err)) fail_msg("%s", err.message);
  assert_true(res->feasible);
  assert_rel(res->x[0], 2e-8, 1e-3);
  /* the cycle at the bound, within the slope there (8 ms over the last 0.45 l/(s.bar): 3.5e-5
   * s for 1e-3 of C) and the solver's tolerance (tune's simulator is reused: 8e-6 s) */
  assert_true(fabs(res->t_stop - pt[NPTS - 1].res.t_stop) <= 5e-5);
  assert_rel(comp(&res->tuned, "g3")->own_params.restriction.C, res->x[0], 1e-15);
  free(res);
}

static void robust_samples(void **state) {
  (void)state;
  pneu_params p;
  load_data(&p, "inline_params.json");
  pneu_disturbance d;
  pneu_error err;
  assert_int_equal(pneu_robust_parse_disturbance("netlist.g3.C:0.2e-8:2e-8", &d, &err), PNEU_EKEY);
  assert_int_equal(pneu_robust_parse_disturbance_in(&p, "netlist.g3.C:0.2e-8:2e-8", &d, &err),
                   PNEU_OK);
  pneu_robust_options ro = pneu_robust_default_options();
  ro.samples = 4;
  ro.run.jobs = 1;
  pneu_sweep_point pt[4];
  assert_int_equal(pneu_robust_count(ro.design, 1, ro.samples), 4);
  if (pneu_robust_run(&p, &d, 1, &ro, pt, 4, &err)) fail_msg("%s", err.message);
  for (int i = 0; i < 4; ++i) {
    assert_int_equal(pt[i].status, PNEU_OK);
    assert_true(pt[i].value[0] >= 0.2e-8 && pt[i].value[0] <= 2e-8);
  }
  pneu_params q = p;
  char set[64];
  snprintf(set, sizeof set, "netlist.g3.C=%.17g", pt[1].value[0]);
  assert_int_equal(pneu_params_set(&q, set, &err), PNEU_OK);
  assert_true(cycle(&q).t_stop == pt[1].res.t_stop);
}

/* The table's group of a restriction that carries its own parameters (the silent group E7
 * suspected): with supply's own (after --set netlist.supply.d) no component reads valve.supply,
 * and --set valve.supply.d (and its lookup, the key of --free/--vary/--disturb) reaches supply's
 * own d, never the unread field: the cycle is the one of netlist.supply.d set to the same value,
 * bit for bit, and not the one before the set. */
static void group_key_reaches_own(void **state) {
  (void)state;
  pneu_params p, q, before;
  pneu_error err;
  load_data(&p, "inline_params.json");
  assert_false(comp(&p, "supply")->own);
  assert_int_equal(pneu_params_set(&p, "sim.t_end=4", &err), PNEU_OK);
  assert_int_equal(pneu_params_set(&p, "netlist.supply.d=0.004", &err), PNEU_OK);
  assert_true(comp(&p, "supply")->own);
  before = q = p;
  const double field = p.valve.supply.d;
  assert_int_equal(pneu_params_set(&p, "valve.supply.d=0.003", &err), PNEU_OK);
  assert_int_equal(pneu_params_set(&q, "netlist.supply.d=0.003", &err), PNEU_OK);
  assert_true(comp(&p, "supply")->own_params.restriction.d == 0.003);
  assert_true(p.valve.supply.d == field); /* the unread field untouched */
  pneu_param_info a, b;
  assert_int_equal(pneu_param_lookup(&p, "valve.supply.d", &a), 1);
  assert_int_equal(pneu_param_lookup(&p, "netlist.supply.d", &b), 1);
  assert_int_equal(a.offset, b.offset);
  pneu_trace ta, tb, t0;
  pneu_result ra, rb, r0;
  run_cycle(&p, &ta, &ra);
  run_cycle(&q, &tb, &rb);
  run_cycle(&before, &t0, &r0);
  assert_true(ra.stopped && rb.stopped && r0.stopped);
  assert_true(ra.t_stop == rb.t_stop && ra.x_stop == rb.x_stop);
  assert_true(ra.t_stop != r0.t_stop);
  pneu_trace_free(&ta);
  pneu_trace_free(&tb);
  pneu_trace_free(&t0);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(lookup),         cmocka_unit_test(sweep_monotonic),
      cmocka_unit_test(fit_recovers),   cmocka_unit_test(tune_to_bound),
      cmocka_unit_test(robust_samples), cmocka_unit_test(group_key_reaches_own),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
