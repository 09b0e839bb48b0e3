/*
 * Tests of the five-stage report (src/io/report.c, report_json.c) and of reading a CSV trace
 * back (src/io/csvread.c).
 *
 * Synthetic traces: a trapezoid speed profile sampled every DT = 1 ms with known corners
 * (0 -> 1 m/s over 0.1 s, 1 m/s until B at 0.4 s, down to 0.1 m/s by 0.5 s, 0.1 m/s until D at
 * 0.65 s, to rest at 0.66 s). The settled points must be found within one sample (DT); boundaries
 * that are events must be exact; the statistics of a piecewise-linear profile are exact (to
 * rounding, 1e-9). Variants: no braking (braking absent), a ramp that never levels off (steady
 * absent), no events (stage column), no acceleration column (finite differences: 2 DT).
 * The paper cycle: stages in order, contiguous, covering [0, t_stop], and near the article.
 * Its JSON in the engineering unit set, parsed by jansson as any JSON reader would: each key in
 * m or Pa is renamed (x_end_mm, p1_end_barg) and reads back to the SI file's value within its
 * 12 printed digits, and the "units" block names the set, the units and the gauge reference.
 */
#define _POSIX_C_SOURCE 200809L
#include "test_util.h"

#include <jansson.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "pneudrive/pneudrive.h"

#define DT 1e-3

typedef struct profile {
  double t_acc, t_B, t_dec, t_D, t_stop, t_last, v1, v2;
  int with_B, with_D, events, accel_column;
} profile;

static profile trapezoid(void) {
  profile p = {0.1, 0.4, 0.5, 0.65, 0.66, 0.7, 1.0, 0.1, 1, 1, 1, 1};
  return p;
}

/* Speed and acceleration (right derivative) of the profile at t. */
static void speed(const profile *p, double t, double *v, double *a) {
  double tD = p->with_D ? p->t_D : INFINITY, tB = p->with_B ? p->t_B : INFINITY;
  if (t < p->t_acc && t < tB) {
    *a = p->v1 / p->t_acc;
    *v = *a * t;
  } else if (t < tB) {
    *v = p->v1;
    *a = 0;
  } else if (t < p->t_dec && t < tD) {
    double v_at_B = tB < p->t_acc ? p->v1 * tB / p->t_acc : p->v1;
    *a = (p->v2 - v_at_B) / (p->t_dec - tB);
    *v = v_at_B + *a * (t - tB);
  } else if (t < tD) {
    *v = p->v2;
    *a = 0;
  } else if (t < p->t_stop) {
    *a = -p->v2 / (p->t_stop - tD);
    *v = p->v2 + *a * (t - tD);
  } else {
    *v = 0;
    *a = 0;
  }
}

static void push_event(pneu_trace *tr, double t, pneu_event_kind kind, int phase) {
  pneu_event e;
  memset(&e, 0, sizeof e);
  e.t = t;
  e.kind = kind;
  e.phase = phase;
  snprintf(e.what, sizeof e.what, "synthetic phase %d", phase);
  assert_int_equal(pneu_trace_push_event(tr, &e), PNEU_OK);
}

/* Build the trace: rows every DT (the corners fall on rows), x by the trapezoidal rule (exact
 * for a piecewise-linear v), p1 = 1e5 + 1e6 t, p2 = 2e5 + 5e5 t, stage column and events. */
static void build(const profile *p, pneu_trace *tr) {
  pneu_trace_init(tr);
  long n = lround(p->t_last / DT);
  double x = 0, v_prev = 0;
  int stage = 1;
  for (long i = 0; i <= n; ++i) {
    double t = (double)i * DT, v, a, row[PNEU_COL_COUNT];
    speed(p, t, &v, &a);
    if (i > 0) x += 0.5 * (v + v_prev) * DT;
    v_prev = v;
    for (int c = 0; c < PNEU_COL_COUNT; ++c) row[c] = 0.0;
    if (p->with_B && t >= p->t_B - 1e-12 && stage < 2) {
      stage = 2;
      if (p->events) push_event(tr, t, PNEU_EVENT_COMMAND, 2);
    }
    if (p->with_D && t >= p->t_D - 1e-12 && stage < 4) {
      stage = 4;
      if (p->events) push_event(tr, t, PNEU_EVENT_COMMAND, 4);
    }
    if (p->with_D && t >= p->t_stop - 1e-12 && stage < 5) {
      stage = 5;
      if (p->events) push_event(tr, t, PNEU_EVENT_STOPPED, 5);
    }
    if (i == 0 && p->events) push_event(tr, 0.0, PNEU_EVENT_COMMAND, 1);
    row[PNEU_COL_TIME] = t;
    row[PNEU_COL_X] = x;
    row[PNEU_COL_V] = v;
    row[PNEU_COL_A] = p->accel_column ? a : NAN;
    row[PNEU_COL_P1] = 1e5 + 1e6 * t;
    row[PNEU_COL_P2] = 2e5 + 5e5 * t;
    row[PNEU_COL_STAGE] = stage;
    assert_int_equal(pneu_trace_push(tr, row), PNEU_OK);
  }
}

static pneu_report analyse(const pneu_trace *tr) {
  pneu_report r;
  pneu_error err;
  if (pneu_report_analyse(tr, NULL, &r, &err)) {
    print_error("%s\n", err.message);
    fail();
  }
  return r;
}

/* Exact position of the trapezoid at a corner time (sum of areas). */
static double area_to(const profile *p, double t) {
  double x = 0, tp = 0, vp = 0, v, a;
  for (long i = 1; (double)i * DT <= t + 1e-12; ++i) {
    double ti = (double)i * DT;
    speed(p, ti, &v, &a);
    x += 0.5 * (v + vp) * (ti - tp);
    tp = ti;
    vp = v;
  }
  return x;
}

static void check_trapezoid(const pneu_report *r, const profile *p, double tol) {
  const pneu_stage_report *s = r->stage;
  for (int k = 0; k < PNEU_STAGE_COUNT; ++k) assert_true(s[k].present);
  /* settled points: within tol of the corner; event boundaries exact */
  assert_close(s[PNEU_STAGE_ACCEL].t_start, 0.0, 0.0);
  assert_close(s[PNEU_STAGE_ACCEL].t_end, p->t_acc, tol);
  assert_close(s[PNEU_STAGE_STEADY].t_start, s[PNEU_STAGE_ACCEL].t_end, 0.0);
  assert_close(s[PNEU_STAGE_STEADY].t_end, p->t_B, 1e-12);
  assert_close(s[PNEU_STAGE_DECEL].t_start, p->t_B, 1e-12);
  assert_close(s[PNEU_STAGE_DECEL].t_end, p->t_dec, tol);
  assert_close(s[PNEU_STAGE_POSITIONING].t_start, s[PNEU_STAGE_DECEL].t_end, 0.0);
  assert_close(s[PNEU_STAGE_POSITIONING].t_end, p->t_D, 1e-12);
  assert_close(s[PNEU_STAGE_BRAKING].t_start, p->t_D, 1e-12);
  assert_close(s[PNEU_STAGE_BRAKING].t_end, p->t_stop, 1e-12);
  assert_true(r->stopped);
  assert_close(r->t_stop, p->t_stop, 1e-12);
  /* plateaus: constant speed, so mean = max = min exactly */
  assert_close(s[PNEU_STAGE_STEADY].v_mean, p->v1, 1e-9);
  assert_close(s[PNEU_STAGE_STEADY].v_max, p->v1, 1e-9);
  assert_close(s[PNEU_STAGE_STEADY].v_min, p->v1, 1e-9);
  assert_close(s[PNEU_STAGE_POSITIONING].v_mean, p->v2, 1e-9);
  /* braking: linear 0.1 -> 0, mean 0.05 */
  assert_close(s[PNEU_STAGE_BRAKING].v_mean, 0.5 * p->v2, 1e-9);
  assert_close(s[PNEU_STAGE_BRAKING].v_min, 0.0, 1e-12);
  assert_close(s[PNEU_STAGE_BRAKING].v_max, p->v2, 1e-9);
  /* end values at event boundaries: the profile's own */
  assert_close(s[PNEU_STAGE_STEADY].p1_end, 1e5 + 1e6 * p->t_B, 1e-6);
  assert_close(s[PNEU_STAGE_STEADY].p2_end, 2e5 + 5e5 * p->t_B, 1e-6);
  assert_close(s[PNEU_STAGE_STEADY].x_end, area_to(p, p->t_B), 1e-9);
  assert_close(s[PNEU_STAGE_BRAKING].x_end, area_to(p, p->t_stop), 1e-9);
  assert_close(r->x_stop, area_to(p, p->t_stop), 1e-9);
}

static void test_trapezoid(void **state) {
  (void)state;
  profile p = trapezoid();
  pneu_trace tr;
  build(&p, &tr);
  pneu_report r = analyse(&tr);
  check_trapezoid(&r, &p, DT);
  /* exact means of the ramps when the corners are found exactly */
  if (fabs(r.stage[PNEU_STAGE_ACCEL].t_end - p.t_acc) < 1e-12) {
    assert_close(r.stage[PNEU_STAGE_ACCEL].v_mean, 0.5 * p.v1, 1e-9);
    assert_close(r.stage[PNEU_STAGE_ACCEL].v_min, 0.0, 1e-12);
    assert_close(r.stage[PNEU_STAGE_ACCEL].v_max, p.v1, 1e-9);
  }
  if (fabs(r.stage[PNEU_STAGE_DECEL].t_end - p.t_dec) < 1e-12)
    assert_close(r.stage[PNEU_STAGE_DECEL].v_mean, 0.5 * (p.v1 + p.v2), 1e-9);
  pneu_trace_free(&tr);
}

/* Without events the commands come from the stage column: same result. */
static void test_trapezoid_stage_column(void **state) {
  (void)state;
  profile p = trapezoid();
  p.events = 0;
  pneu_trace tr;
  build(&p, &tr);
  assert_int_equal(tr.nevents, 0);
  pneu_report r = analyse(&tr);
  check_trapezoid(&r, &p, DT);
  pneu_trace_free(&tr);
}

/* Without an acceleration column a is a central difference of v: corners blur by one sample
 * on each side, so the settled points are within 2 DT. */
static void test_trapezoid_no_accel_column(void **state) {
  (void)state;
  profile p = trapezoid();
  p.accel_column = 0;
  pneu_trace tr;
  build(&p, &tr);
  pneu_report r = analyse(&tr);
  check_trapezoid(&r, &p, 2 * DT);
  pneu_trace_free(&tr);
}

/* No D: braking absent, positioning lasts to the end of the trace, no stop; the JSON has the
 * braking stage with "present": false and null numbers, and a null t_stop_s. */
static void test_no_braking(void **state) {
  (void)state;
  profile p = trapezoid();
  p.with_D = 0;
  p.t_last = 0.6;
  pneu_trace tr;
  build(&p, &tr);
  pneu_report r = analyse(&tr);
  assert_false(r.stage[PNEU_STAGE_BRAKING].present);
  assert_true(isnan(r.stage[PNEU_STAGE_BRAKING].t_start));
  assert_true(isnan(r.stage[PNEU_STAGE_BRAKING].v_mean));
  assert_true(r.stage[PNEU_STAGE_POSITIONING].present);
  assert_close(r.stage[PNEU_STAGE_POSITIONING].t_end, 0.6, 1e-12);
  assert_false(r.stopped);
  assert_true(isnan(r.t_stop));

  char dir[] = "/tmp/pneu_report_XXXXXX", path[128];
  assert_non_null(mkdtemp(dir));
  snprintf(path, sizeof path, "%s/report.json", dir);
  pneu_error err;
  assert_int_equal(pneu_report_write_json(&r, NULL, path, &err), PNEU_OK);
  FILE *f = fopen(path, "r");
  assert_non_null(f);
  char text[8192];
  size_t n = fread(text, 1, sizeof text - 1, f);
  text[n] = '\0';
  fclose(f);
  const char *b = strstr(text, "\"name\": \"braking\"");
  assert_non_null(b);
  assert_non_null(strstr(b, "\"present\": false"));
  assert_non_null(strstr(b, "\"t_start_s\": null"));
  assert_non_null(strstr(b, "\"x_end_m\": null"));
  assert_non_null(strstr(text, "\"t_stop_s\": null"));
  assert_non_null(strstr(text, "\"solver\""));
  /* exactly five stages, the other four present */
  int present = 0;
  for (const char *s = text; (s = strstr(s, "\"present\": true")); ++s) ++present;
  assert_int_equal(present, 4);
  unlink(path);
  rmdir(dir);
  pneu_trace_free(&tr);
}

/* The speed is still rising at B: acceleration fills [0, t_B], steady is absent. */
static void test_never_settles(void **state) {
  (void)state;
  profile p = trapezoid();
  p.t_acc = 0.5; /* the ramp would end after B */
  p.v1 = 2.0;    /* a = 4 m/s² > a_settle */
  pneu_trace tr;
  build(&p, &tr);
  pneu_report r = analyse(&tr);
  assert_true(r.stage[PNEU_STAGE_ACCEL].present);
  assert_close(r.stage[PNEU_STAGE_ACCEL].t_end, p.t_B, 1e-12);
  assert_false(r.stage[PNEU_STAGE_STEADY].present);
  assert_true(r.stage[PNEU_STAGE_DECEL].present);
  assert_close(r.stage[PNEU_STAGE_DECEL].t_start, p.t_B, 1e-12);
  pneu_trace_free(&tr);
}

/* Stricter criterion, later (or equal) settled points; bad options and traces are refused. */
static void test_criterion_options(void **state) {
  (void)state;
  profile p = trapezoid();
  p.t_acc = 0.2; /* ramp of 5 m/s² */
  pneu_trace tr;
  build(&p, &tr);
  pneu_report_options o;
  pneu_report_default_options(&o);
  assert_close(o.a_settle, 1.0, 0.0);
  assert_close(o.t_settle, 0.02, 0.0);
  pneu_report a, b;
  pneu_error err;
  assert_int_equal(pneu_report_analyse(&tr, &o, &a, &err), PNEU_OK);
  o.a_settle = 6.0; /* above the ramp's 5 m/s²: no transient at all, zero-length stage */
  assert_int_equal(pneu_report_analyse(&tr, &o, &b, &err), PNEU_OK);
  assert_close(b.stage[PNEU_STAGE_ACCEL].t_end, 0.0, 0.0);
  assert_true(b.stage[PNEU_STAGE_STEADY].present);
  assert_close(a.stage[PNEU_STAGE_ACCEL].t_end, 0.2, DT);
  o.a_settle = 0.0;
  assert_int_equal(pneu_report_analyse(&tr, &o, &b, &err), PNEU_EINVAL);
  assert_non_null(strstr(err.message, "a_settle"));
  pneu_trace empty;
  pneu_trace_init(&empty);
  assert_int_equal(pneu_report_analyse(&empty, NULL, &b, &err), PNEU_EINVAL);
  pneu_trace_free(&tr);
}

/* ---- the paper cycle ---------------------------------------------------------------------- */

static void paper(pneu_params *p, pneu_trace *tr, pneu_result *res) {
  pneu_error err;
  char path[512];
  snprintf(path, sizeof path, "%s/examples/paper.json", PNEU_SOURCE_DIR);
  pneu_params_default(p);
  pneu_sim *s = NULL; /* fail() longjmps, but clang -Wsometimes-uninitialized cannot know */
  pneu_trace_init(tr);
  if (pneu_params_load_file(p, path, &err) || pneu_sim_create(&s, p, &err) ||
      pneu_sim_run(s, tr, res, &err)) {
    print_error("%s\n", err.message);
    fail();
  }
  pneu_sim_destroy(s);
}

static void test_paper_cycle(void **state) {
  (void)state;
  pneu_params p;
  pneu_trace tr;
  pneu_result res;
  paper(&p, &tr, &res);
  assert_true(res.stopped);
  pneu_report r = analyse(&tr);
  const pneu_stage_report *s = r.stage;
  /* all five reached, in order, contiguous (to rounding), covering [0, t_stop] */
  for (int k = 0; k < PNEU_STAGE_COUNT; ++k) {
    assert_true(s[k].present);
    assert_lt(s[k].t_start, s[k].t_end);
    if (k > 0) assert_close(s[k].t_start, s[k - 1].t_end, 0.0);
  }
  assert_close(s[0].t_start, 0.0, 0.0);
  assert_close(s[PNEU_STAGE_BRAKING].t_end, res.t_stop, 0.0);
  /* event boundaries are the simulator's command times */
  assert_close(s[PNEU_STAGE_STEADY].t_end, res.t_cmd[1], 0.0);
  assert_close(s[PNEU_STAGE_BRAKING].t_start, res.t_cmd[3], 0.0);
  /* near the article (docs/validation.md §1): accelerates for ~0.1 s (here within 0.05-0.15 s), steady
   * ~0.85 m/s (0.6-1.0), positioning ~0.075 m/s (0.03-0.15, and < 1/4 of steady) */
  assert_true(s[0].t_end > 0.05 && s[0].t_end < 0.15);
  assert_true(s[1].v_mean > 0.6 && s[1].v_mean < 1.0);
  assert_true(s[3].v_mean > 0.03 && s[3].v_mean < 0.15);
  assert_lt(s[3].v_mean, 0.25 * s[1].v_mean);
  /* drain side rises during the steady stage, both chambers during deceleration/positioning */
  assert_lt(s[0].p2_end, s[1].p2_end);
  assert_lt(s[1].p2_end, s[2].p2_end);
  assert_lt(s[2].p1_end, s[3].p1_end);
  assert_lt(s[2].p2_end, s[3].p2_end);
  /* at rest at the stop, at the reported position */
  assert_close(s[PNEU_STAGE_BRAKING].v_min, 0.0, 1e-6);
  assert_close(s[PNEU_STAGE_BRAKING].x_end, res.x_stop, 1e-6);
  assert_close(r.x_stop, res.x_stop, 1e-6);

  /* the same report from the CSV read back (9 significant digits, events from the stage
   * column): boundaries within 1e-8 s */
  char dir[] = "/tmp/pneu_report_XXXXXX", path[128];
  assert_non_null(mkdtemp(dir));
  snprintf(path, sizeof path, "%s/paper.csv", dir);
  pneu_error err;
  assert_int_equal(pneu_trace_write_csv(&tr, path, &err), PNEU_OK);
  pneu_trace back;
  pneu_trace_init(&back);
  if (pneu_trace_read_csv(&back, path, &err)) {
    print_error("%s\n", err.message);
    fail();
  }
  assert_int_equal(back.rows, tr.rows);
  pneu_report rb = analyse(&back);
  for (int k = 0; k < PNEU_STAGE_COUNT; ++k) {
    assert_int_equal(rb.stage[k].present, s[k].present);
    assert_close(rb.stage[k].t_start, s[k].t_start, 1e-8);
    assert_close(rb.stage[k].t_end, s[k].t_end, 1e-8);
    assert_rel(rb.stage[k].p1_end, s[k].p1_end, 1e-7);
  }
  /* JSON with the run's result */
  snprintf(path, sizeof path, "%s/report.json", dir);
  assert_int_equal(pneu_report_write_json(&r, &res, path, &err), PNEU_OK);
  FILE *f = fopen(path, "r");
  assert_non_null(f);
  char text[8192];
  size_t n = fread(text, 1, sizeof text - 1, f);
  text[n] = '\0';
  fclose(f);
  assert_non_null(strstr(text, "\"x_target_m\": 0.363"));
  /* every number known; only the exit from the band is not, as the carriage holds it */
  char *hold = strstr(text, "\"t_left_band_s\": null");
  assert_non_null(hold);
  memset(hold, ' ', strlen("\"t_left_band_s\": null"));
  assert_null(strstr(text, "null"));
  unlink(path);
  snprintf(path, sizeof path, "%s/paper.csv", dir);
  unlink(path);
  rmdir(dir);
  pneu_trace_free(&back);
  pneu_trace_free(&tr);
}

static json_t *load_json(const char *path) {
  json_error_t je;
  json_t *doc = json_load_file(path, 0, &je);
  if (!doc) {
    print_error("%s:%d: %s\n", path, je.line, je.text);
    fail();
  }
  return doc;
}

/* A number of a JSON object; NAN for null. */
static double jnum(const json_t *o, const char *key) {
  const json_t *v = json_object_get(o, key);
  if (json_is_null(v)) return NAN;
  if (!json_is_number(v)) {
    print_error("no number \"%s\"\n", key);
    fail();
  }
  return json_number_value(v);
}

static void test_json_engineering(void **state) {
  (void)state;
  pneu_params p;
  pneu_trace tr;
  pneu_result res;
  paper(&p, &tr, &res);
  pneu_report r = analyse(&tr);
  char dir[] = "/tmp/pneu_report_XXXXXX", si_path[128], eng_path[128];
  assert_non_null(mkdtemp(dir));
  snprintf(si_path, sizeof si_path, "%s/si.json", dir);
  snprintf(eng_path, sizeof eng_path, "%s/eng.json", dir);
  const double p_atm = 0.98e5; /* not the default: the reference must be the one given */
  pneu_error err;
  assert_int_equal(pneu_report_write_json_units(&r, &res, si_path, PNEU_UNITS_SI, 0, p_atm, &err),
                   PNEU_OK);
  assert_int_equal(pneu_report_write_json_units(&r, &res, eng_path, PNEU_UNITS_ENGINEERING, 1,
                                                p_atm, &err),
                   PNEU_OK);
  json_t *si = load_json(si_path), *eng = load_json(eng_path);
  const json_t *us = json_object_get(si, "units"), *ue = json_object_get(eng, "units");
  assert_string_equal(json_string_value(json_object_get(us, "set")), "si");
  assert_string_equal(json_string_value(json_object_get(us, "length")), "m");
  assert_string_equal(json_string_value(json_object_get(us, "pressure")), "Pa");
  assert_string_equal(json_string_value(json_object_get(ue, "set")), "engineering");
  assert_string_equal(json_string_value(json_object_get(ue, "length")), "mm");
  assert_string_equal(json_string_value(json_object_get(ue, "pressure")), "bar gauge");
  assert_string_equal(json_string_value(json_object_get(ue, "pressure_reference")), "gauge");
  assert_string_equal(json_string_value(json_object_get(ue, "p_atm_unit")), "bar");
  assert_close(jnum(ue, "p_atm"), 0.98, 1e-12);
  /* the stages: renamed keys read back to the SI file's within the printed 12 digits */
  const json_t *ss = json_object_get(si, "stages"), *se = json_object_get(eng, "stages");
  assert_int_equal(json_array_size(se), PNEU_STAGE_COUNT);
  for (size_t k = 0; k < PNEU_STAGE_COUNT; ++k) {
    const json_t *a = json_array_get(ss, k), *b = json_array_get(se, k);
    assert_null(json_object_get(b, "x_end_m"));
    assert_null(json_object_get(b, "p1_end_Pa"));
    const double x = jnum(a, "x_end_m"), p1 = jnum(a, "p1_end_Pa"), p2 = jnum(a, "p2_end_Pa");
    assert_close(jnum(b, "x_end_mm") * 1e-3, x, 1e-11 * fabs(x));
    assert_close(jnum(b, "p1_end_barg") * 1e5 + p_atm, p1, 1e-11 * p1);
    assert_close(jnum(b, "p2_end_barg") * 1e5 + p_atm, p2, 1e-11 * p2);
    assert_close(jnum(b, "t_end_s"), jnum(a, "t_end_s"), 0.0); /* times stay SI */
    assert_close(jnum(b, "v_max_m_s"), jnum(a, "v_max_m_s"), 0.0);
    assert_close(x, r.stage[k].x_end, 1e-11 * fabs(x));
  }
  const json_t *fs = json_object_get(si, "final"), *fe = json_object_get(eng, "final");
  assert_close(jnum(fe, "x_stop_mm"), 1e3 * res.x_stop, 1e-11 * 1e3 * res.x_stop);
  assert_close(jnum(fe, "x_target_mm"), 363.0, 1e-9);
  assert_close(jnum(fe, "error_mm") * 1e-3, jnum(fs, "error_m"), 1e-11 * fabs(res.error));
  assert_close(jnum(fe, "air_kg"), jnum(fs, "air_kg"), 0.0);
  json_decref(si);
  json_decref(eng);
  unlink(si_path);
  unlink(eng_path);
  rmdir(dir);
  pneu_trace_free(&tr);
}

/* CSV reader errors name the file and line. */
static void test_csv_read_errors(void **state) {
  (void)state;
  char dir[] = "/tmp/pneu_report_XXXXXX", path[128];
  assert_non_null(mkdtemp(dir));
  snprintf(path, sizeof path, "%s/bad.csv", dir);
  const char *cases[][2] = {
      {"", "bad.csv:1: empty file"},
      {"x_m,v_m_s\n0,0\n", "no \"time_s\" column"},
      {"time_s,x_m\n0,0\n0.1\n", "bad.csv:3: 1 fields, expected 2"},
      {"time_s,x_m\n0,0\n0.1,abc\n", "bad.csv:3:5: column x_m: \"abc\" is not a number"},
      {"time_s,x_m\n0,0\n0.1,nan\n", "bad.csv:3:5: column x_m: \"nan\" is not a finite number"},
      {"time_s,x_m,v_m_s\n0,0,0\n0.1,0, -inf\n", "bad.csv:3:8: column v_m_s: \"-inf\" is not a finite"},
      {"time_s,x_m,v_m_s\n0,0,0\n0.1,0,1e999\n", "bad.csv:3:7: column v_m_s: \"1e999\" is not a finite"},
      {"time_s,x_m\n0.2,0\n0.1,0\n", "bad.csv:3: time_s = 0.1 is before"},
      {"time_s,x_m,time_s\n0,0,0\n", "bad.csv:1:12: column \"time_s\" appears twice"},
      {"time_s,stage\n0,7\n", "bad.csv:2: stage = 7"},
      {"time_s,x_m\n", "no data rows"},
  };
  for (size_t i = 0; i < sizeof cases / sizeof cases[0]; ++i) {
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs(cases[i][0], f);
    fclose(f);
    pneu_trace tr;
    pneu_trace_init(&tr);
    pneu_error err;
    assert_int_not_equal(pneu_trace_read_csv(&tr, path, &err), PNEU_OK);
    if (!strstr(err.message, cases[i][1])) {
      print_error("case %zu: message \"%s\" lacks \"%s\"\n", i, err.message, cases[i][1]);
      fail();
    }
    assert_null(strchr(err.message, '\n'));
    pneu_trace_free(&tr);
  }
  /* unknown columns are skipped, missing ones are NaN */
  FILE *f = fopen(path, "w");
  fputs("time_s,extra,stage\n0,5,1\n0.1,5,2\n0.2,5,4\n0.3,5,5\n", f);
  fclose(f);
  pneu_trace tr;
  pneu_trace_init(&tr);
  pneu_error err;
  assert_int_equal(pneu_trace_read_csv(&tr, path, &err), PNEU_OK);
  assert_int_equal(tr.rows, 4);
  assert_true(isnan(pneu_trace_row(&tr, 0)[PNEU_COL_X]));
  /* events: A, B (0.1), D (0.2), stopped (0.3); no C */
  assert_int_equal(tr.nevents, 4);
  assert_int_equal(tr.events[1].phase, PNEU_PHASE_SLOW);
  assert_close(tr.events[1].t, 0.1, 0.0);
  assert_int_equal(tr.events[2].phase, PNEU_PHASE_BRAKE);
  assert_int_equal(tr.events[3].kind, PNEU_EVENT_STOPPED);
  pneu_trace_free(&tr);
  unlink(path);
  rmdir(dir);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_trapezoid),
      cmocka_unit_test(test_trapezoid_stage_column),
      cmocka_unit_test(test_trapezoid_no_accel_column),
      cmocka_unit_test(test_no_braking),
      cmocka_unit_test(test_never_settles),
      cmocka_unit_test(test_criterion_options),
      cmocka_unit_test(test_paper_cycle),
      cmocka_unit_test(test_csv_read_errors),
      cmocka_unit_test(test_json_engineering),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
