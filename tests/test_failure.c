/*
 * Solver failure diagnostics (src/solve/sim.c) and `pneudrive run --keep-partial`.
 *
 * A failure is forced with a tiny step budget (sim.max_steps): the integrator stops with
 * CV_TOO_MUCH_WORK / ARK_TOO_MUCH_WORK after exactly that many steps. The message must name the
 * solver, the time, the solver's reason, the drive's modes (controller phase, carriage, brake)
 * and every state by name with its value and unit; the trace keeps the rows up to the failure,
 * all finite; the result reports the time reached. The CLI exits 1 with one line on stderr and
 * writes nothing, unless --keep-partial is given: then FILE.partial.csv (FILE without its .csv)
 * holds the trace up to the failure and FILE itself is never touched.
 */
#define _POSIX_C_SOURCE 200809L

#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "circuit/circuit.h"
#include "pneudrive/output.h"
#include "pneudrive/pneudrive.h"
#include "test_util.h"

static void defaults(pneu_params *p, int level, int solver, int brake) {
  pneu_params_default(p);
  p->control.level = level;
  p->sim.solver = solver;
  p->brake.type = brake;
}

/* Run p; expect PNEU_ESOLVER; return the message's time. */
static double run_failing(const pneu_params *p, pneu_trace *tr, pneu_result *res, pneu_error *err) {
  pneu_sim *s;
  pneu_status st = pneu_sim_create(&s, p, err);
  if (st != PNEU_OK) {
    print_error("create: %s\n", err->message);
    fail();
  }
  st = pneu_sim_run(s, tr, res, err);
  pneu_sim_destroy(s);
  if (st != PNEU_ESOLVER) {
    print_error("status %d, expected PNEU_ESOLVER (%d): %s\n", st, PNEU_ESOLVER, err->message);
    fail();
  }
  assert_int_equal(err->code, PNEU_ESOLVER);
  assert_null(strchr(err->message, '\n'));
  const char *at = strstr(err->message, " failed at t = ");
  assert_non_null(at);
  double t = -1;
  assert_int_equal(sscanf(at, " failed at t = %lf s: ", &t), 1);
  return t;
}

static void expect_in(const char *msg, const char *needle) {
  if (!strstr(msg, needle)) {
    print_error("message lacks \"%s\":\n%s\n", needle, msg);
    fail();
  }
}

/* Every state of the layout appears as "name = <number> unit" in the state list. */
static void expect_every_state(const pneu_params *p, const char *msg) {
  static pneu_circuit c; /* large; static keeps it off the stack */
  pneu_circuit_init(&c, p);
  const char *state = strstr(msg, "state: ");
  assert_non_null(state);
  for (int i = 0; i < c.L.n; ++i) {
    char key[64];
    snprintf(key, sizeof key, "%s%s = ", i ? ", " : "state: ", c.state_name[i]);
    const char *hit = strstr(state, key);
    if (!hit) {
      print_error("state %s missing in: %s\n", c.state_name[i], msg);
      fail();
    }
    char *end;
    double v = strtod(hit + strlen(key), &end);
    assert_true(end != hit + strlen(key) && isfinite(v));
    size_t ul = strlen(c.state_unit[i]);
    if (!(end[0] == ' ' && strncmp(end + 1, c.state_unit[i], ul) == 0 &&
          (end[1 + ul] == ',' || end[1 + ul] == ';' || end[1 + ul] == '\0'))) {
      print_error("state %s: unit \"%s\" missing after the value in: %s\n", c.state_name[i],
                  c.state_unit[i], msg);
      fail();
    }
  }
}

static void check_partial_trace(const pneu_trace *tr, double t_fail) {
  assert_true(tr->rows >= 1);
  double prev = -1;
  for (size_t r = 0; r < tr->rows; ++r) {
    const double *row = pneu_trace_row(tr, r);
    for (int c = 0; c < PNEU_COL_COUNT; ++c) assert_true(isfinite(row[c]));
    assert_true(row[PNEU_COL_TIME] >= prev);
    prev = row[PNEU_COL_TIME];
  }
  /* the message prints t with 9 significant digits */
  assert_true(prev <= t_fail * (1 + 1e-8) + 1e-12);
}

static const char *phase_text(int phase) {
  static const char *names[] = {"?", "phase A (accelerate)", "phase B (slow down)",
                                "phase C (supply and drain closed)", "phase D (brake)",
                                "phase stopped"};
  return phase >= 1 && phase <= 5 ? names[phase] : names[0];
}

/* A tiny budget: CVODE (BDF) reports its reason, the budget, the modes and every state. */
static void budget_failure(int level, int solver, int brake) {
  pneu_params p;
  defaults(&p, level, solver, brake);
  p.sim.max_steps = 50;
  pneu_trace tr;
  pneu_trace_init(&tr);
  pneu_result res;
  pneu_error err;
  double t = run_failing(&p, &tr, &res, &err);
  const char *msg = err.message;
  expect_in(msg, solver == PNEU_SOLVER_BDF ? "CVODE failed at t = " : "ARKODE failed at t = ");
  /* The budget runs out inside an integrator call (SUNDIALS' flag and text are given) or
   * exactly at its end (checked before the next call). */
  if (strstr(msg, "TOO_MUCH_WORK")) {
    expect_in(msg, solver == PNEU_SOLVER_BDF ? ": CV_TOO_MUCH_WORK, the step budget"
                                             : ": ARK_TOO_MUCH_WORK, the step budget");
    expect_in(msg, "mxstep steps taken"); /* SUNDIALS' own text, kept */
  } else {
    expect_in(msg, " s: the step budget");
  }
  expect_in(msg, "the step budget sim.max_steps = 50 is used up");
  /* the modes, as the trace's last row has them */
  static const char *const carriage[] = {"stuck", "sliding +x", "sliding -x",
                                         "at its low stop", "at its high stop"};
  const double *last = pneu_trace_row(&tr, tr.rows - 1);
  int mode = (int)last[PNEU_COL_MODE];
  assert_true(mode >= 0 && mode <= 4);
  char want[160];
  snprintf(want, sizeof want, "; drive in phase A (accelerate), carriage %s", carriage[mode]);
  expect_in(msg, want);
  expect_in(msg, last[PNEU_COL_FBRAKE] > 0 ? ", brake engaged; state: " : ", brake released; state: ");
  expect_every_state(&p, msg);
  assert_int_equal(res.stats.steps, 50); /* exactly the budget was spent */
  assert_true(t > 0 && t < 0.1);
  assert_close(res.t_end, t, 1e-8 * t);
  check_partial_trace(&tr, t);
  pneu_trace_free(&tr);
}

static void budget_bdf_program(void **state) {
  (void)state;
  budget_failure(PNEU_LEVEL_PROGRAM, PNEU_SOLVER_BDF, PNEU_BRAKE_PRESSURE);
}

static void budget_rk45_program(void **state) {
  (void)state;
  budget_failure(PNEU_LEVEL_PROGRAM, PNEU_SOLVER_RK45, PNEU_BRAKE_PRESSURE);
}

static void budget_bdf_circuit_spring(void **state) {
  (void)state;
  budget_failure(PNEU_LEVEL_CIRCUIT, PNEU_SOLVER_BDF, PNEU_BRAKE_SPRING);
}

static void budget_rk45_circuit(void **state) {
  (void)state;
  budget_failure(PNEU_LEVEL_CIRCUIT, PNEU_SOLVER_RK45, PNEU_BRAKE_PRESSURE);
}

/* Budgets that run out later in the cycle: the phase named is the phase the trace ends in. */
static void phase_matches_trace(void **state) {
  (void)state;
  pneu_params p;
  defaults(&p, PNEU_LEVEL_PROGRAM, PNEU_SOLVER_BDF, PNEU_BRAKE_PRESSURE);
  int seen[6] = {0};
  for (double budget = 25; budget <= 800; budget += 25) {
    p.sim.max_steps = budget;
    pneu_sim *s;
    pneu_trace tr;
    pneu_result res;
    pneu_error err;
    pneu_trace_init(&tr);
    assert_int_equal(pneu_sim_create(&s, &p, &err), PNEU_OK);
    pneu_status st = pneu_sim_run(s, &tr, &res, &err);
    pneu_sim_destroy(s);
    if (st == PNEU_OK) { /* enough budget for the whole cycle */
      pneu_trace_free(&tr);
      break;
    }
    assert_int_equal(st, PNEU_ESOLVER);
    int phase = (int)pneu_trace_row(&tr, tr.rows - 1)[PNEU_COL_STAGE];
    expect_in(err.message, phase_text(phase));
    seen[phase] = 1;
    pneu_trace_free(&tr);
  }
  assert_true(seen[1] && seen[2]); /* failures in A and in B were exercised */
}

/* The budget changes nothing but the limit: 0 (none) and the default give identical runs. */
static void budget_does_not_change_results(void **state) {
  (void)state;
  pneu_result r[2];
  for (int k = 0; k < 2; ++k) {
    pneu_params p;
    defaults(&p, PNEU_LEVEL_PROGRAM, PNEU_SOLVER_BDF, PNEU_BRAKE_PRESSURE);
    if (k) p.sim.max_steps = 0;
    pneu_sim *s;
    pneu_error err;
    assert_int_equal(pneu_sim_create(&s, &p, &err), PNEU_OK);
    assert_int_equal(pneu_sim_run(s, NULL, &r[k], &err), PNEU_OK);
    pneu_sim_destroy(s);
  }
  assert_true(r[0].stopped && r[1].stopped);
  assert_true(r[0].x_stop == r[1].x_stop && r[0].t_stop == r[1].t_stop);
  assert_int_equal(r[0].stats.steps, r[1].stats.steps);
}

/* A simulator reused after a failure runs the next cycle normally. */
static void reuse_after_failure(void **state) {
  (void)state;
  pneu_params p;
  defaults(&p, PNEU_LEVEL_PROGRAM, PNEU_SOLVER_BDF, PNEU_BRAKE_PRESSURE);
  pneu_sim *s;
  pneu_result fresh, res;
  pneu_error err;
  assert_int_equal(pneu_sim_create(&s, &p, &err), PNEU_OK);
  assert_int_equal(pneu_sim_run(s, NULL, &fresh, &err), PNEU_OK);
  p.sim.max_steps = 30;
  assert_int_equal(pneu_sim_set_params(s, &p, &err), PNEU_OK);
  assert_int_equal(pneu_sim_run(s, NULL, &res, &err), PNEU_ESOLVER);
  p.sim.max_steps = 1e6;
  assert_int_equal(pneu_sim_set_params(s, &p, &err), PNEU_OK);
  assert_int_equal(pneu_sim_run(s, NULL, &res, &err), PNEU_OK);
  pneu_sim_destroy(s);
  assert_true(res.stopped);
  assert_close(res.x_stop, fresh.x_stop, 1e-9);
  assert_close(res.t_stop, fresh.t_stop, 1e-9);
}

/* pneu_sim_run has one exit: a run that fails outside the integrator (here the trace reaching
 * sim.max_rows, which the events' extra rows exceed) still reports the statistics and the time
 * reached, as a solver failure does; both solvers. */
static void failure_reports_progress(void **state) {
  (void)state;
  for (int solver = 0; solver < 2; ++solver) {
    pneu_params p;
    defaults(&p, PNEU_LEVEL_PROGRAM, solver, PNEU_BRAKE_PRESSURE);
    p.sim.t_hold = p.sim.t_end;                             /* on to t_end after the stop */
    p.sim.max_rows = floor(p.sim.t_end / p.sim.dt_out) + 1; /* the output grid, no event row */
    pneu_sim *s;
    pneu_error err;
    pneu_trace tr;
    pneu_result res;
    pneu_trace_init(&tr);
    assert_int_equal(pneu_sim_create(&s, &p, &err), PNEU_OK);
    assert_int_equal(pneu_sim_run(s, &tr, &res, &err), PNEU_ELIMIT);
    expect_in(err.message, "sim.max_rows");
    print_message("%s: %s; t_end %.6f s, %ld steps, %ld events\n", pneu_solver_name(solver),
                  err.message, res.t_end, res.stats.steps, res.stats.events);
    assert_true(res.t_end > 0.0 && res.t_end < p.sim.t_end);
    assert_true(res.stats.steps > 0 && res.stats.rhs_evals > res.stats.steps);
    assert_true(res.stats.events >= 1);
    /* the last row recorded is at or before the time reached */
    assert_true(tr.rows == (size_t)p.sim.max_rows);
    assert_true(pneu_trace_row(&tr, tr.rows - 1)[PNEU_COL_TIME] <= res.t_end);
    pneu_trace_free(&tr);
    pneu_sim_destroy(s);
  }
}

/* sim.max_steps is a parameter like the others: whole numbers in [0, 1e9]. */
static void budget_parameter(void **state) {
  (void)state;
  pneu_params p;
  pneu_error err;
  pneu_params_default(&p);
  assert_true(p.sim.max_steps == 1e6);
  assert_int_equal(pneu_params_set(&p, "sim.max_steps=2000", &err), PNEU_OK);
  assert_true(p.sim.max_steps == 2000);
  assert_int_equal(pneu_params_set(&p, "sim.max_steps=-1", &err), PNEU_ERANGE);
  expect_in(err.message, "sim.max_steps");
  p.sim.max_steps = 10.5;
  assert_int_equal(pneu_params_validate(&p, &err), PNEU_ERANGE);
  expect_in(err.message, "sim.max_steps: 10.5 is not a whole number");
}

/* ---- the CLI ------------------------------------------------------------------------------ */

static char dir[64];

static int file_exists(const char *path) {
  struct stat sb;
  return stat(path, &sb) == 0;
}

static int run_cli(const char *args) {
  char cmd[2048];
  snprintf(cmd, sizeof cmd, "'%s' run '%s/examples/paper.json' %s >'%s/stdout' 2>'%s/stderr'",
           PNEU_CLI, PNEU_SOURCE_DIR, args, dir, dir);
  int rc = system(cmd);
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

static int count_lines(const char *path, char *first, size_t size) {
  FILE *f = fopen(path, "r");
  if (!f) return -1;
  int n = 0, c, prev = '\n';
  size_t k = 0;
  while ((c = fgetc(f)) != EOF) {
    if (n == 0 && c != '\n' && k + 1 < size) first[k++] = (char)c;
    if (c == '\n') ++n;
    prev = c;
  }
  if (prev != '\n') ++n;
  if (size) first[k] = '\0';
  fclose(f);
  return n;
}

static int setup_dir(void **state) {
  (void)state;
  snprintf(dir, sizeof dir, "/tmp/pneu_failure_XXXXXX");
  return mkdtemp(dir) ? 0 : -1;
}

static int remove_dir(void **state) {
  (void)state;
  char cmd[128];
  snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
  return system(cmd) == 0 ? 0 : -1;
}

/* Without --keep-partial a failed run writes nothing and keeps an existing output. */
static void cli_failure_writes_nothing(void **state) {
  (void)state;
  char args[512], out[256], partial[256], err_path[256], first[1024];
  snprintf(out, sizeof out, "%s/out.csv", dir);
  snprintf(partial, sizeof partial, "%s/out.partial.csv", dir);
  snprintf(err_path, sizeof err_path, "%s/stderr", dir);
  unlink(out);
  unlink(partial);
  snprintf(args, sizeof args, "-o '%s' --set sim.max_steps=50", out);
  assert_int_equal(run_cli(args), 1);
  assert_int_equal(count_lines(err_path, first, sizeof first), 1);
  expect_in(first, "pneudrive: ");
  expect_in(first, "paper.json: CVODE failed at t = ");
  expect_in(first, "sim.max_steps = 50 is used up");
  expect_in(first, "state: x = ");
  assert_false(file_exists(out));
  assert_false(file_exists(partial));

  FILE *f = fopen(out, "w");
  assert_non_null(f);
  fputs("precious\n", f);
  fclose(f);
  assert_int_equal(run_cli(args), 1);
  assert_int_equal(count_lines(out, first, sizeof first), 1);
  assert_string_equal(first, "precious");
  assert_false(file_exists(partial));
  unlink(out);
}

/* --keep-partial: FILE.partial.csv with the trace up to the failure; FILE untouched. */
static void cli_keep_partial(void **state) {
  (void)state;
  char args[512], out[256], partial[256], err_path[256], first[1024];
  snprintf(out, sizeof out, "%s/out.csv", dir);
  snprintf(partial, sizeof partial, "%s/out.partial.csv", dir);
  snprintf(err_path, sizeof err_path, "%s/stderr", dir);
  unlink(partial);
  FILE *f = fopen(out, "w");
  assert_non_null(f);
  fputs("precious\n", f);
  fclose(f);
  snprintf(args, sizeof args, "-o '%s' --keep-partial --set sim.max_steps=200", out);
  assert_int_equal(run_cli(args), 1);
  int n = count_lines(err_path, first, sizeof first);
  assert_true(n >= 1);
  expect_in(first, "CVODE failed at t = ");
  assert_true(file_exists(partial));
  assert_int_equal(count_lines(out, first, sizeof first), 1);
  assert_string_equal(first, "precious");

  /* The partial trace reads back; its last time is before the failure's. */
  pneu_trace tr;
  pneu_error err;
  pneu_trace_init(&tr);
  assert_int_equal(pneu_trace_read_csv(&tr, partial, &err), PNEU_OK);
  char msg[1024];
  count_lines(err_path, msg, sizeof msg);
  double t = -1;
  const char *at = strstr(msg, "failed at t = ");
  assert_non_null(at);
  assert_int_equal(sscanf(at, "failed at t = %lf", &t), 1);
  check_partial_trace(&tr, t);
  assert_true(tr.rows > 10);
  pneu_trace_free(&tr);

  /* Without -o there is nothing to keep: a usage error. */
  assert_int_equal(run_cli("--keep-partial --set sim.max_steps=50"), 2);
  unlink(out);
  unlink(partial);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(budget_bdf_program),
      cmocka_unit_test(budget_rk45_program),
      cmocka_unit_test(budget_bdf_circuit_spring),
      cmocka_unit_test(budget_rk45_circuit),
      cmocka_unit_test(phase_matches_trace),
      cmocka_unit_test(budget_does_not_change_results),
      cmocka_unit_test(reuse_after_failure),
      cmocka_unit_test(failure_reports_progress),
      cmocka_unit_test(budget_parameter),
      cmocka_unit_test(cli_failure_writes_nothing),
      cmocka_unit_test(cli_keep_partial),
  };
  return cmocka_run_group_tests(tests, setup_dir, remove_dir);
}
