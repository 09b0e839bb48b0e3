/*
 * Identification: parameters perturbed away from a known set are recovered from a trace
 * generated with the known set; target files and traces with errors are located errors.
 */
#define _POSIX_C_SOURCE 200809L
#include "pneudrive/pneudrive.h"
#include "test_util.h"

#include <unistd.h>

#include <stdlib.h>
#include <string.h>

#include "pneudrive/pneudrive.h"
#include "pneudrive/fit.h"

static const char *tmp_path(const char *name) {
  static char buf[4][256];
  static int k;
  const char *dir = getenv("TMPDIR") ? getenv("TMPDIR") : "/tmp";
  k = (k + 1) % 4;
  snprintf(buf[k], sizeof buf[k], "%s/pneu_test_fit_%d_%s", dir, (int)getpid(), name);
  return buf[k];
}

/* Two parameters perturbed by +15 % and -12 % are recovered within 2 % from x, P1 and P2. */
static void recovers_two_parameters(void **state) {
  (void)state;
  pneu_params truth;
  load_example(&truth, "paper.json");
  pneu_error err;
  pneu_sim *s;
  pneu_trace tr;
  pneu_result r;
  pneu_trace_init(&tr);
  assert_int_equal(pneu_sim_create(&s, &truth, &err), PNEU_OK);
  assert_int_equal(pneu_sim_run(s, &tr, &r, &err), PNEU_OK);
  pneu_sim_destroy(s);
  const char *csv = tmp_path("trace.csv");
  assert_int_equal(pneu_trace_write_csv(&tr, csv, &err), PNEU_OK);
  pneu_trace_free(&tr);

  pneu_fit_data data;
  if (pneu_fit_load_trace(csv, "x_m,p1_Pa,p2_Pa", &data, &err)) {
    print_error("%s\n", err.message);
    fail();
  }
  remove(csv);
  pneu_params start = truth;
  start.valve.supply.d *= 1.15;
  start.valve.drain_fast.d *= 0.88;
  pneu_fit_free fr[2] = {{"valve.supply.d", 0.004, 0.009, ""}, {"valve.drain_fast.d", 0.005, 0.011, ""}};
  pneu_fit_options opt = pneu_fit_default_options();
  opt.starts = 2;
  pneu_fit_result *res = malloc(sizeof *res);
  assert_non_null(res);
  assert_int_equal(pneu_fit(&start, fr, 2, NULL, 0, &data, &opt, NULL, NULL, res, &err), PNEU_OK);
  assert_rel(res->x[0], truth.valve.supply.d, 0.02);
  assert_rel(res->x[1], truth.valve.drain_fast.d, 0.02);
  assert_lt(res->cost, 1e-3 * res->cost0);
  /* identifiable: finite uncertainty, far below the recovered value */
  assert_lt(res->sigma[0], 0.02 * res->x[0]);
  assert_lt(res->sigma[1], 0.02 * res->x[1]);
  free(res);
  pneu_fit_data_free(&data);
}

static void write_file(const char *path, const char *text) {
  FILE *f = fopen(path, "w");
  assert_non_null(f);
  fputs(text, f);
  fclose(f);
}

/* Bad traces: missing column, non-monotonic time, NaN, ragged row — located errors. */
static void bad_traces(void **state) {
  (void)state;
  static const struct { const char *text, *columns, *expect; pneu_status code; } cases[] = {
      {"time_s,x_m\n0,0\n0.1,0.01\n", "x_m,p1_Pa", "column \"p1_Pa\" is missing", PNEU_EKEY},
      {"time_s,x_m\n0,0\n0.2,0.01\n0.1,0.02\n", "x_m", ":4:1: time_s 0.1 is not after", PNEU_ECONSIST},
      {"time_s,x_m\n0,0\n0.1,nan\n", "x_m", ":3:5: x_m: \"nan\" is not a finite number", PNEU_EPARSE},
      {"time_s,x_m\n0,0\n0.1\n", "x_m", ":3: 1 fields, the header has 2", PNEU_EPARSE},
      {"x_m,p1_Pa\n0,1\n", "x_m", "no time_s column", PNEU_EPARSE},
      {"", "x_m", "empty file", PNEU_EPARSE},
  };
  const char *path = tmp_path("bad.csv");
  for (size_t i = 0; i < sizeof cases / sizeof cases[0]; ++i) {
    write_file(path, cases[i].text);
    pneu_fit_data d;
    pneu_error err;
    pneu_status st = pneu_fit_load_trace(path, cases[i].columns, &d, &err);
    if (st != cases[i].code || !strstr(err.message, cases[i].expect) || strchr(err.message, '\n')) {
      print_error("case %zu: status %d, message \"%s\", expected \"%s\"\n", i, st, err.message,
                  cases[i].expect);
      fail();
    }
  }
  remove(path);
}

/* Bad targets: unknown feature, zero tolerance, wrong unit, not JSON — located. */
static void bad_targets(void **state) {
  (void)state;
  static const struct { const char *text, *expect; } cases[] = {
      {"{\"targets\": [\n {\"feature\": \"steady.speed\", \"value\": 1, \"tol\": 1}]}", ":2:3: targets[0].feature: unknown feature"},
      {"{\"targets\": [{\"feature\": \"steady.t_end_s\", \"value\": 1, \"tol\": 0}]}", "targets[0].tol: 0 must be > 0 s"},
      {"{\"targets\": [{\"feature\": \"steady.t_end_s\", \"value\": \"3 bar\", \"tol\": 1}]}", "not a time"},
      {"{\"targets\": [{\"feature\": \"steady.t_end_s\", \"tol\": 1}]}", "missing \"value\""},
      {"{\"targets\": 3}", "expected {\"targets\""},
      {"{\"targets\": [", "invalid JSON"},
  };
  const char *path = tmp_path("targets.json");
  for (size_t i = 0; i < sizeof cases / sizeof cases[0]; ++i) {
    write_file(path, cases[i].text);
    pneu_fit_target tg[8];
    int n;
    pneu_error err;
    pneu_status st = pneu_fit_load_targets(path, tg, 8, &n, &err);
    if (st == PNEU_OK || !strstr(err.message, cases[i].expect)) {
      print_error("case %zu: status %d, message \"%s\", expected \"%s\"\n", i, st, err.message,
                  cases[i].expect);
      fail();
    }
  }
  remove(path);
  /* the article's targets load */
  pneu_fit_target tg[PNEU_FIT_MAX_TARGETS];
  int n;
  pneu_error err;
  assert_int_equal(pneu_fit_load_targets(PNEU_SOURCE_DIR "/examples/paper_targets.json", tg,
                                         PNEU_FIT_MAX_TARGETS, &n, &err), PNEU_OK);
  assert_int_equal(n, 11);
  assert_close(tg[8].value, 4.0e5, 1e-6); /* "4.0 bar" */
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(recovers_two_parameters),
      cmocka_unit_test(bad_traces),
      cmocka_unit_test(bad_targets),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
