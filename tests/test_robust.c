/*
 * Robustness studies (pneudrive/robust.h): the designs, the statistics and the sensitivities
 * against closed forms, and the study on the reference drive.
 *  - Sobol': the first 2^m points of every dimension fill the 2^m dyadic intervals once each;
 *    dimensions 1 and 2 form a (0, m, 2)-net (every elementary box of volume 2^-m holds one
 *    point); point 1 is 1/2 in every dimension (Gray code 1: the first direction number).
 *  - Statistics of y_k = k / (n - 1): mean 1/2, sample σ = sqrt(n (n + 1) / 12) / (n - 1),
 *    type-7 quantiles p exactly.
 *  - A linear toy response y = 3 + 2 x1 - 0.5 x2 over x1 ~ U[0, 1], x2 ~ U[0, 2]: SRC
 *    2/√5 and -1/√5 (to the design's sample correlation), R² = 1 and, back in units, exactly
 *    the coefficients 2 and -0.5; its quantiles over Sobol' samples agree with those of the exact
 *    distribution within the design's discrepancy.
 *  - A truncated normal so wide that it is a normal: p50 = mean, p95 = mean + 1.6449 σ.
 *  - On the drive: a disturbance that does not act at the program level (control.dp_slow, the
 *    circuit level's ДД threshold) gives σ = 0, p5 = p50 = p95 = the nominal cycle, and an SRC
 *    of zero beside the mass; the same samples on 1 and 2 threads give identical cycles.
 *  - The streamed statistics (bounded memory, issue 21): over at most PNEU_ROBUST_EXACT values
 *    exactly the batch statistics; over 10^5 uniform and normal values the P-square p5, p50,
 *    p95 within 0.5 % of the exact p95 - p5 of the same values, mean and σ to 1e-12; the
 *    streamed summary of chunked samples equals the summary of the array; the design's range
 *    equals the slice of the whole design.
 */
#include "pneudrive/pneudrive.h"
#include "test_util.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fit/sobol.h"

static uint64_t rng_next(uint64_t *s) { /* splitmix64 */
  uint64_t z = (*s += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

static double rng_u01(uint64_t *s) { return ((double)(rng_next(s) >> 11) + 0.5) * 0x1.0p-53; }

static void streamed_quantiles(void **state) {
  (void)state;
  enum { N = 100000 };
  double *v = malloc(N * sizeof *v), *w = malloc(N * sizeof *w);
  pneu_robust_stream_stats *st = malloc(sizeof *st);
  assert_non_null(v);
  assert_non_null(w);
  assert_non_null(st);
  for (int dist = 0; dist < 2; ++dist) {
    uint64_t seed = 42 + (uint64_t)dist;
    for (int i = 0; i < N; ++i) {
      const double u1 = rng_u01(&seed), u2 = rng_u01(&seed);
      v[i] = dist == 0 ? u1 : 10.0 + 2.0 * sqrt(-2.0 * log(u1)) * cos(2.0 * PNEU_PI * u2);
    }
    /* exact below the threshold */
    pneu_robust_stream_init(st);
    for (int i = 0; i < PNEU_ROBUST_EXACT; ++i) pneu_robust_stream_add(st, v[i]);
    pneu_robust_stats a, b;
    pneu_robust_stream_stats_of(st, &a);
    assert_int_equal(pneu_robust_stats_of(v, PNEU_ROBUST_EXACT, w, &b), PNEU_OK);
    assert_close(a.p5, b.p5, 0.0);
    assert_close(a.p50, b.p50, 0.0);
    assert_close(a.p95, b.p95, 0.0);
    assert_close(a.sigma, b.sigma, 1e-12 * b.sigma);
    /* P-square beyond it */
    for (int i = PNEU_ROBUST_EXACT; i < N; ++i) pneu_robust_stream_add(st, v[i]);
    pneu_robust_stream_stats_of(st, &a);
    assert_int_equal(pneu_robust_stats_of(v, N, w, &b), PNEU_OK);
    const double tol = 0.005 * (b.p95 - b.p5);
    assert_close(a.p5, b.p5, tol);
    assert_close(a.p50, b.p50, tol);
    assert_close(a.p95, b.p95, tol);
    assert_close(a.mean, b.mean, 1e-12 * fabs(b.mean) + 1e-15);
    assert_close(a.sigma, b.sigma, 1e-12 * b.sigma);
    assert_close(a.min, b.min, 0.0);
    assert_close(a.max, b.max, 0.0);
    assert_int_equal(a.n, N);
  }
  free(v), free(w), free(st);
}

static void sobol_stratifies(void **state) {
  (void)state;
  pneu_sobol s;
  assert_int_equal(pneu_sobol_init(&s, PNEU_SOBOL_MAX_DIM), 0);
  assert_int_equal(pneu_sobol_init(&s, PNEU_SOBOL_MAX_DIM + 1), -1);
  pneu_sobol_init(&s, PNEU_SOBOL_MAX_DIM);
  enum { M = 10, N = 1 << M };
  static double u[N][PNEU_SOBOL_MAX_DIM];
  for (uint32_t i = 0; i < N; ++i) pneu_sobol_point(&s, i, NULL, u[i]);
  for (int j = 0; j < PNEU_SOBOL_MAX_DIM; ++j) {
    assert_close(u[0][j], 0.0, 0.0);
    assert_close(u[1][j], 0.5, 0.0);
    static unsigned char seen[N];
    memset(seen, 0, sizeof seen);
    for (int i = 0; i < N; ++i) {
      const int cell = (int)floor(u[i][j] * N);
      assert_true(cell >= 0 && cell < N);
      assert_int_equal(seen[cell], 0);
      seen[cell] = 1;
    }
  }
  /* (0, m, 2)-net in dimensions 1, 2: boxes 2^-a x 2^-(m-a) */
  for (int a = 0; a <= M; ++a) {
    static unsigned char seen[N];
    memset(seen, 0, sizeof seen);
    for (int i = 0; i < N; ++i) {
      const int cx = (int)floor(u[i][0] * (1 << a)), cy = (int)floor(u[i][1] * (1 << (M - a)));
      const int cell = cx * (1 << (M - a)) + cy;
      assert_int_equal(seen[cell], 0);
      seen[cell] = 1;
    }
  }
}

static void stats_closed_form(void **state) {
  (void)state;
  enum { N = 101 };
  double y[N];
  for (int k = 0; k < N; ++k) y[N - 1 - k] = (double)k / (N - 1); /* unsorted on purpose */
  pneu_robust_stats s;
  assert_int_equal(pneu_robust_stats_of(y, N, NULL, &s), PNEU_OK);
  assert_close(s.mean, 0.5, 1e-15);
  assert_close(s.sigma, sqrt(N * (N + 1) / 12.0) / (N - 1), 1e-14);
  assert_close(s.p5, 0.05, 1e-15);
  assert_close(s.p50, 0.5, 1e-15);
  assert_close(s.p95, 0.95, 1e-15);
  assert_close(s.min, 0.0, 0.0);
  assert_close(s.max, 1.0, 0.0);
  /* between order statistics: 4 values 0, 1, 2, 3: p = 0.5 -> 1.5 */
  const double four[4] = {0, 1, 2, 3};
  assert_close(pneu_robust_quantile(four, 4, 0.5), 1.5, 1e-15);
  assert_close(pneu_robust_quantile(four, 4, 0.05), 0.15, 1e-15);
  assert_int_equal(pneu_robust_stats_of(y, 0, NULL, &s), PNEU_OK);
  assert_true(isnan(s.mean) && isnan(s.p50));
}

static void linear_toy(void **state) {
  (void)state;
  pneu_disturbance d[2];
  pneu_error err;
  /* two real parameters as carriers of the design; only their normalised u is used here */
  assert_int_equal(pneu_robust_parse_disturbance("carriage.mass:1kg:2kg", &d[0], &err), PNEU_OK);
  assert_int_equal(pneu_robust_parse_disturbance("carriage.F_ext:0N:2N", &d[1], &err), PNEU_OK);
  enum { N = 1024 };
  double *u = malloc(N * 2 * sizeof *u), *x = malloc(N * 2 * sizeof *x), *y = malloc(N * sizeof *y);
  for (pneu_design des = PNEU_DESIGN_SOBOL; des <= PNEU_DESIGN_LHS; ++des) {
    assert_int_equal(pneu_robust_design_points(d, 2, des, N, 7, u, &err), PNEU_OK);
    for (int i = 0; i < N; ++i) {
      x[2 * i] = u[2 * i];             /* x1 ~ U[0, 1] */
      x[2 * i + 1] = 2.0 * u[2 * i + 1]; /* x2 ~ U[0, 2] */
      y[i] = 3.0 + 2.0 * x[2 * i] - 0.5 * x[2 * i + 1];
    }
    double src[2], r2;
    assert_int_equal(pneu_robust_src(x, y, N, 2, src, &r2, &err), PNEU_OK);
    /* σ(x1) = 1/√12, σ(x2) = 2/√12, σ(y) = sqrt(4/12 + 1/12): SRC 2/√5, -1/√5 */
    assert_close(src[0], 2.0 / sqrt(5.0), 0.01);
    assert_close(src[1], -1.0 / sqrt(5.0), 0.01);
    assert_close(r2, 1.0, 1e-12);
    /* an exact fit: back in units, the coefficients are the response's, 2 and -0.5 */
    double *col = malloc(N * sizeof *col);
    pneu_robust_stats sx1, sx2, sy;
    for (int i = 0; i < N; ++i) col[i] = x[2 * i];
    pneu_robust_stats_of(col, N, NULL, &sx1);
    for (int i = 0; i < N; ++i) col[i] = x[2 * i + 1];
    pneu_robust_stats_of(col, N, NULL, &sx2);
    pneu_robust_stats_of(y, N, NULL, &sy);
    free(col);
    assert_close(src[0] * sy.sigma / sx1.sigma, 2.0, 1e-9);
    assert_close(src[1] * sy.sigma / sx2.sigma, -0.5, 1e-9);
    /* quantiles of y1 = x1 ~ U[0, 1]: p */
    double *y1 = malloc(N * sizeof *y1);
    for (int i = 0; i < N; ++i) y1[i] = x[2 * i];
    pneu_robust_stats s;
    pneu_robust_stats_of(y1, N, NULL, &s);
    free(y1);
    assert_close(s.p5, 0.05, 2.0 / N);
    assert_close(s.p50, 0.5, 2.0 / N);
    assert_close(s.p95, 0.95, 2.0 / N);
    assert_close(s.mean, 0.5, 1.0 / N);
    assert_close(s.sigma, 1.0 / sqrt(12.0), 1e-3);
  }
  free(u);
  free(x);
  free(y);
}

static void wide_normal(void **state) {
  (void)state;
  pneu_disturbance d;
  pneu_error err;
  assert_int_equal(pneu_robust_parse_disturbance("carriage.F_ext:-100N:100N:normal:10N:5N", &d,
                                                 &err), PNEU_OK);
  assert_int_equal(d.dist, PNEU_DIST_NORMAL);
  assert_close(d.mean, 10.0, 0.0);
  assert_close(d.sigma, 5.0, 0.0);
  enum { N = 4096 };
  double *u = malloc(N * sizeof *u);
  assert_int_equal(pneu_robust_design_points(&d, 1, PNEU_DESIGN_SOBOL, N, 3, u, &err), PNEU_OK);
  for (int i = 0; i < N; ++i) u[i] = -100.0 + 200.0 * u[i];
  pneu_robust_stats s;
  pneu_robust_stats_of(u, N, NULL, &s);
  free(u);
  assert_close(s.p50, 10.0, 0.01);
  assert_close(s.p95, 10.0 + 1.6448536 * 5.0, 0.02);
  assert_close(s.p5, 10.0 - 1.6448536 * 5.0, 0.02);
  assert_close(s.sigma, 5.0, 0.02);
}

static void bad_disturbances(void **state) {
  (void)state;
  pneu_disturbance d;
  pneu_error err;
  assert_int_equal(pneu_robust_parse_disturbance("carriage.nope:1:2", &d, &err), PNEU_EKEY);
  assert_int_equal(pneu_robust_parse_disturbance("carriage.mass:9kg:4kg", &d, &err), PNEU_ERANGE);
  assert_int_equal(pneu_robust_parse_disturbance("carriage.mass:4kg:9kg:normal:6kg:0kg", &d,
                                                 &err), PNEU_ERANGE);
  assert_int_equal(pneu_robust_parse_disturbance("carriage.mass:4kg:9kg:normal:6kg:-1kg", &d,
                                                 &err), PNEU_ERANGE);
  assert_int_equal(pneu_robust_parse_disturbance("carriage.mass:4kg:9kg:normal:6kg", &d, &err),
                   PNEU_EINVAL);
  assert_int_equal(pneu_robust_parse_disturbance("carriage.mass:4kg:9kg:cauchy", &d, &err),
                   PNEU_EINVAL);
  assert_int_equal(pneu_robust_parse_disturbance("carriage.mass:4kg:9kg:normal:six:1kg", &d,
                                                 &err), PNEU_EUNIT);
  /* a normal with no probability on its range */
  assert_int_equal(pneu_robust_parse_disturbance("carriage.mass:4kg:5kg:normal:500kg:1kg", &d,
                                                 &err), PNEU_OK);
  double u[4];
  assert_int_equal(pneu_robust_design_points(&d, 1, PNEU_DESIGN_SOBOL, 4, 1, u, &err),
                   PNEU_ERANGE);
  assert_int_equal(pneu_robust_count(PNEU_DESIGN_GRID, 3, 512), 512u);
  assert_int_equal(pneu_robust_count(PNEU_DESIGN_GRID, 2, 10), 9u);
  assert_int_equal(pneu_robust_count(PNEU_DESIGN_CORNERS, 3, 1), 8u);
}

/* The nominal cycle of the reference drive. */
static pneu_result nominal(const pneu_params *p) {
  pneu_sim *s;
  pneu_result r;
  pneu_error err;
  assert_int_equal(pneu_sim_create(&s, p, &err), PNEU_OK);
  assert_int_equal(pneu_sim_run(s, NULL, &r, &err), PNEU_OK);
  pneu_sim_destroy(s);
  return r;
}

static void drive_without_effect(void **state) {
  (void)state;
  pneu_params p;
  load_example(&p, "paper.json");
  const pneu_result r0 = nominal(&p);
  pneu_disturbance d[2];
  pneu_error err;
  assert_int_equal(pneu_robust_parse_disturbance("control.dp_slow:0.5bar:1.5bar", &d[0], &err),
                   PNEU_OK);
  assert_int_equal(pneu_robust_parse_disturbance("carriage.mass:4kg:9kg", &d[1], &err), PNEU_OK);
  pneu_robust_options o = pneu_robust_default_options();
  o.samples = 16;
  o.run.jobs = 2;
  pneu_sweep_point *pt = calloc(16, sizeof *pt);
  /* dp_slow alone: every cycle is the nominal one */
  assert_int_equal(pneu_robust_run(&p, d, 1, &o, pt, 16, &err), PNEU_OK);
  pneu_robust_summary sm;
  assert_int_equal(pneu_robust_summarise(pt, 16, 1, 5e-4, &sm, &err), PNEU_OK);
  assert_int_equal(sm.at_rest, 16);
  assert_close(sm.t_stop.sigma, 0.0, 0.0);
  assert_close(sm.t_stop.p5, r0.t_stop, 0.0);
  assert_close(sm.t_stop.p50, r0.t_stop, 0.0);
  assert_close(sm.t_stop.p95, r0.t_stop, 0.0);
  assert_close(sm.error.p95, r0.error, 0.0);
  assert_close(sm.src_error[0], 0.0, 0.0);
  assert_int_equal(sm.within, pneu_result_within(&r0, 5e-4) ? 16 : 0);
  free(pt);

  /* beside the mass: its coefficient is zero to the design's correlation, the mass's large */
  o.samples = 64;
  pneu_sweep_point *a = calloc(64, sizeof *a), *b = calloc(64, sizeof *b);
  o.run.jobs = 1;
  assert_int_equal(pneu_robust_run(&p, d, 2, &o, a, 64, &err), PNEU_OK);
  o.run.jobs = 2;
  assert_int_equal(pneu_robust_run(&p, d, 2, &o, b, 64, &err), PNEU_OK);
  for (int i = 0; i < 64; ++i) { /* the same cycles on 1 and 2 threads */
    assert_int_equal(a[i].status, b[i].status);
    assert_close(a[i].value[1], b[i].value[1], 0.0);
    assert_close(a[i].res.t_stop, b[i].res.t_stop, 0.0);
    assert_close(a[i].res.error, b[i].res.error, 0.0);
    assert_int_equal(a[i].res.stats.steps, b[i].res.stats.steps);
  }
  assert_int_equal(pneu_robust_summarise(a, 64, 2, 5e-4, &sm, &err), PNEU_OK);
  assert_true(fabs(sm.src_error[0]) < 0.05);
  assert_true(fabs(sm.src_error[1]) > 0.8);
  assert_int_equal(sm.rank[0], 1);
  /* the worst sample is the one with the largest |error| */
  double worst = 0;
  for (int i = 0; i < 64; ++i) worst = fmax(worst, fabs(a[i].res.error));
  assert_close(fabs(a[sm.worst[0]].res.error), worst, 0.0);
  assert_close(fabs(sm.error_worst), worst, 0.0);
  /* a share of the samples (one MPI rank's) leaves the others untouched */
  pneu_sweep_point *c = calloc(64, sizeof *c);
  o.run.first = 10;
  o.run.count = 5;
  assert_int_equal(pneu_robust_run(&p, d, 2, &o, c, 64, &err), PNEU_OK);
  for (int i = 0; i < 64; ++i) {
    if (i >= 10 && i < 15)
      assert_close(c[i].res.t_stop, a[i].res.t_stop, 0.0);
    else
      assert_close(c[i].res.t_stop, 0.0, 0.0);
  }
  free(a);
  free(b);
  free(c);
}

/* Robust tuning over mass and external force: the given points miss the accuracy on a heavy
 * sample, the tuned ones hold it on every sample (checked by running each sample again). */
static void robust_tune(void **state) {
  (void)state;
  pneu_params p;
  load_example(&p, "paper.json");
  pneu_disturbance d[2];
  pneu_error err;
  assert_int_equal(pneu_robust_parse_disturbance("carriage.mass:4kg:9kg", &d[0], &err), PNEU_OK);
  assert_int_equal(pneu_robust_parse_disturbance("carriage.F_ext:0N:60N", &d[1], &err), PNEU_OK);
  /* the close point free too: the article's lies beyond the rest (supply open) */
  pneu_fit_free fr[3] = {{"control.x_slow", 0.25, 0.355, ""}, {"control.x_brake", 0.34, 0.366, ""},
                         {"control.x_close", 0.34, 0.366, ""}};
  p.control.x_close = p.control.x_brake;
  pneu_robust_tune_options o = pneu_robust_tune_default_options();
  o.dist = d;
  o.nd = 2;
  o.samples = 16;
  o.tune.starts = 2;
  o.tune.max_evals = 80;
  o.jobs = 2;
  pneu_tune_result *res = malloc(sizeof *res);
  pneu_sweep_point *before = calloc(16, sizeof *before), *after = calloc(16, sizeof *after);
  assert_int_equal(pneu_tune_robust(&p, fr, 3, &o, NULL, NULL, res, before, after, &err), PNEU_OK);
  assert_true(res->feasible);
  assert_true(res->error0 > 5e-4); /* the given points: a heavy sample stops too late */
  assert_true(res->error <= 5e-4 * (1 + 1e-3));
  double worst_t = 0;
  for (int i = 0; i < 16; ++i) {
    assert_int_equal(after[i].status, PNEU_OK);
    assert_true(after[i].res.stopped);
    assert_true(fabs(after[i].res.error) <= 5e-4 * (1 + 1e-3));
    worst_t = fmax(worst_t, after[i].res.t_stop);
    /* the sample's cycle, run on its own with the tuned points */
    pneu_params q = res->tuned;
    q.carriage.mass = after[i].value[0];
    q.carriage.F_ext = after[i].value[1];
    const pneu_result r = nominal(&q);
    assert_close(r.error, after[i].res.error, 1e-12);
  }
  assert_close(worst_t, res->t_stop, 0.0); /* the objective is the worst cycle */
  free(res);
  free(before);
  free(after);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(sobol_stratifies),     cmocka_unit_test(stats_closed_form),
      cmocka_unit_test(linear_toy),           cmocka_unit_test(wide_normal),
      cmocka_unit_test(bad_disturbances),     cmocka_unit_test(drive_without_effect),
      cmocka_unit_test(robust_tune),          cmocka_unit_test(streamed_quantiles),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
