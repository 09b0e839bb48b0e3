/*
 * The physical domain of the state (issue 11, item 11; src/solve/domain.c, docs/model.md
 * "Physical domain") and the parameter combinations that cannot be physical
 * (src/circuit/params.c, physical_consistency).
 *
 * Facts asserted:
 *   - the bounds follow the published layout of every level, brake and thermal model: each
 *     state in Pa gets 0 < p < 100 p_м, each state in K gets T > 0, the carriage -x01 <= x <=
 *     L + x02, and nothing else; a state just beyond a bound breaks exactly that bound; the
 *     solver's one event indicator is the smallest margin over the state's scale (1e-15),
 *     positive inside, negative just beyond any bound, and names that bound;
 *   - runs that leave the domain stop with PNEU_ESOLVER, one line naming the bound, and the
 *     state printed at the located crossing (the value on the bound to the 6 digits printed);
 *   - the reference examples (both levels, both solvers) stay inside the domain in every row;
 *   - `check`/validation reject dead lengths below 1 % of the bore, a start pressed through the
 *     low stop's dead length, and pressure thresholds outside [p_a, p_м], with the key first;
 *     the values just inside each limit are accepted.
 */
#define _POSIX_C_SOURCE 200809L

#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "circuit/circuit.h"
#include "pneudrive/pneudrive.h"
#include "solve/domain.h"
#include "test_util.h"

static void expect_in(const char *msg, const char *needle) {
  if (!strstr(msg, needle)) {
    print_error("message lacks \"%s\":\n%s\n", needle, msg);
    fail();
  }
}

/* The value printed for state `name` in a failure message ("name = <v> unit"). */
static double state_value(const char *msg, const char *name) {
  char key[64];
  snprintf(key, sizeof key, ", %s = ", name);
  const char *hit = strstr(msg, key);
  if (!hit) {
    snprintf(key, sizeof key, "state: %s = ", name);
    hit = strstr(msg, key);
  }
  if (!hit) {
    print_error("state %s not in: %s\n", name, msg);
    fail();
  }
  return strtod(hit + strlen(key), NULL);
}

/* ---- the bounds ---------------------------------------------------------------------------- */

static void check_layout(int level, int brake, int thermal) {
  static pneu_circuit c; /* large: off the stack */
  pneu_params p;
  pneu_params_default(&p);
  p.control.level = level;
  p.brake.type = brake;
  p.gas.thermal = thermal;
  pneu_circuit_init(&c, &p);
  pneu_domain d;
  const int n = pneu_domain_init(&d, &c);
  int n_pa = 0, n_k = 0;
  for (int i = 0; i < c.L.n; ++i) {
    n_pa += strcmp(c.state_unit[i], "Pa") == 0;
    n_k += strcmp(c.state_unit[i], "K") == 0;
  }
  assert_true(n_pa >= 5);
  assert_true(thermal == PNEU_THERMAL_ENERGY ? n_k >= 5 : n_k == 0);
  assert_int_equal(n, 2 * n_pa + n_k + 2);
  int x_lo = 0, x_hi = 0;
  for (int k = 0; k < n; ++k) {
    const pneu_domain_bound *b = &d.b[k];
    const char *unit = c.state_unit[b->state];
    if (strcmp(unit, "Pa") == 0) {
      assert_true(b->upper ? b->limit == 100 * p.gas.p_supply : b->limit == 0.0);
      assert_false(b->closed);
    } else if (strcmp(unit, "K") == 0) {
      assert_false(b->upper);
      assert_true(b->limit == 0.0);
    } else {
      assert_int_equal(b->state, c.L.x);
      assert_true(b->closed);
      if (b->upper) {
        assert_true(b->limit == p.cylinder.stroke + p.cylinder.x02);
        ++x_hi;
      } else {
        assert_true(b->limit == -p.cylinder.x01);
        ++x_lo;
      }
    }
  }
  assert_int_equal(x_lo, 1);
  assert_int_equal(x_hi, 1);

  double y[PNEU_MAX_STATES], g[PNEU_DOMAIN_MAX];
  pneu_circuit_initial(&c, y);
  assert_int_equal(pneu_domain_broken(&d, y), -1);
  pneu_domain_indicators(&d, y, g);
  for (int k = 0; k < n; ++k) assert_true(g[k] > 0);
  { /* one event indicator for all bounds: the smallest scaled margin, positive inside */
    assert_int_equal(d.nroots, 1);
    double gr[1], low = INFINITY;
    pneu_domain_roots(&d, y, gr);
    for (int k = 0; k < n; ++k) low = fmin(low, g[k] / c.scale[d.b[k].state]);
    assert_true(gr[0] > 0);
    assert_rel(gr[0], low, 1e-15);
    const int none[1] = {0};
    assert_int_equal(pneu_domain_crossed(&d, y, none), -1);
  }
  /* one state at a time just beyond each bound: exactly that bound is reported */
  for (int k = 0; k < n; ++k) {
    const pneu_domain_bound *b = &d.b[k];
    double z[PNEU_MAX_STATES];
    memcpy(z, y, sizeof z);
    const double step = fmax(1e-9, 1e-12 * fabs(b->limit));
    z[b->state] = b->upper ? b->limit + step : b->limit - step;
    assert_int_equal(pneu_domain_broken(&d, z), k);
    { /* the solver's one indicator is negative there, and names this bound */
      double gr[1];
      const int found[1] = {-1};
      pneu_domain_roots(&d, z, gr);
      assert_true(gr[0] < 0);
      assert_int_equal(pneu_domain_crossed(&d, z, found), k);
    }
    if (!b->closed) { /* open bounds: the limit itself is outside */
      z[b->state] = b->limit;
      assert_int_equal(pneu_domain_broken(&d, z), k);
    } else {
      z[b->state] = b->limit;
      assert_int_equal(pneu_domain_broken(&d, z), -1);
    }
    z[b->state] = NAN;
    assert_true(pneu_domain_broken(&d, z) >= 0);
    char text[256], want[64];
    pneu_domain_describe(&d, &c, k, text, sizeof text);
    snprintf(want, sizeof want, "%s %s", c.state_name[b->state], b->upper ? "<" : ">");
    expect_in(text, want);
    snprintf(want, sizeof want, " %s (", c.state_unit[b->state]);
    expect_in(text, want);
  }
}

static void bounds_follow_layout(void **state) {
  (void)state;
  for (int level = 0; level < 2; ++level)
    for (int brake = 0; brake < 2; ++brake)
      for (int thermal = 0; thermal < 3; ++thermal) check_layout(level, brake, thermal);
}

/* ---- runs ---------------------------------------------------------------------------------- */

/* Run p; expect PNEU_ESOLVER with the domain bound `bound` named; return the message. */
static const char *run_out_of_domain(const pneu_params *p, pneu_trace *tr, const char *bound) {
  static pneu_error err;
  pneu_sim *s;
  pneu_result res;
  assert_int_equal(pneu_sim_create(&s, p, &err), PNEU_OK);
  pneu_status st = pneu_sim_run(s, tr, &res, &err);
  pneu_sim_destroy(s);
  if (st != PNEU_ESOLVER) {
    print_error("status %d, expected PNEU_ESOLVER: %s\n", st, err.message);
    fail();
  }
  assert_null(strchr(err.message, '\n'));
  expect_in(err.message, " failed at t = ");
  expect_in(err.message, "the state left its physical domain, bound ");
  expect_in(err.message, bound);
  expect_in(err.message, "; drive in phase ");
  expect_in(err.message, "; state: x = ");
  double t = -1;
  assert_int_equal(sscanf(strstr(err.message, " failed at t = "), " failed at t = %lf", &t), 1);
  assert_close(res.t_end, t, 1e-8 * t);
  return err.message;
}

/* External force -100 kN (towards +x): chamber 2 is crushed against the high stop; the run
 * stops where p2 reaches 100 p_м = 6e7 Pa (the unchecked run went on to 1.6e18 Pa and
 * x = 0.61 m on the 0.4 m stroke). Both levels, both solvers. */
static void pull_through_the_high_stop(void **state) {
  (void)state;
  for (int level = 0; level < 2; ++level)
    for (int solver = 0; solver < 2; ++solver) {
      pneu_params p;
      load_example(&p, level ? "paper_circuit.json" : "paper.json");
      p.sim.solver = solver;
      p.carriage.F_ext = -1e5;
      pneu_trace tr;
      pneu_trace_init(&tr);
      const char *msg =
          run_out_of_domain(&p, &tr, "bound p2 < 6e+07 Pa (100 x the supply gas.p_supply) broken");
      assert_rel(state_value(msg, "p2"), 6e7, 1e-5); /* located on the bound */
      /* every recorded row is inside the domain */
      for (size_t r = 0; r < tr.rows; ++r) {
        const double *row = pneu_trace_row(&tr, r);
        assert_lt(row[PNEU_COL_P2], 6e7);
        assert_true(row[PNEU_COL_X] <= p.cylinder.stroke + p.cylinder.x02);
      }
      pneu_trace_free(&tr);
    }
}

/* Pushed at +100 kN from mid-stroke (a start at rest on the stop is rejected by validation):
 * chamber 1 is crushed against the low stop, p1 reaches its bound. */
static void push_through_the_low_stop(void **state) {
  (void)state;
  pneu_params p;
  load_example(&p, "paper.json");
  p.carriage.F_ext = 1e5;
  p.carriage.x_init = 0.2;
  const char *msg = run_out_of_domain(&p, NULL, "bound p1 < 6e+07 Pa (100 x the supply");
  assert_rel(state_value(msg, "p1"), 6e7, 1e-5);
  assert_true(state_value(msg, "x") >= -p.cylinder.x01);
}

/* Loose tolerances (rtol = atol = 1e-2) with the isothermal model: the small jet-sensor
 * chambers overshoot below vacuum. Each configuration either stops on a "> 0 Pa" bound with
 * the pressure located at 0 (within 1 Pa), or stays positive in every row; the set exercises the
 * bound (at least one stops). */
static void loose_tolerances_stop_at_vacuum(void **state) {
  (void)state;
  int stopped = 0;
  for (int level = 0; level < 2; ++level)
    for (int solver = 0; solver < 2; ++solver) {
      pneu_params p;
      load_example(&p, level ? "paper_circuit.json" : "paper.json");
      p.sim.solver = solver;
      p.gas.thermal = PNEU_THERMAL_ISOTHERMAL;
      p.sim.rtol = p.sim.atol = 1e-2;
      pneu_sim *s;
      pneu_trace tr;
      pneu_result res;
      pneu_error err;
      pneu_trace_init(&tr);
      assert_int_equal(pneu_sim_create(&s, &p, &err), PNEU_OK);
      pneu_status st = pneu_sim_run(s, &tr, &res, &err);
      pneu_sim_destroy(s);
      if (st == PNEU_ESOLVER && strstr(err.message, "physical domain")) {
        const char *b = strstr(err.message, "bound p");
        assert_non_null(b);
        char name[8] = {0};
        assert_int_equal(sscanf(b, "bound %7s > 0 Pa (absolute pressure) broken", name), 1);
        assert_close(state_value(err.message, name), 0.0, 1.0);
        ++stopped;
      } else {
        assert_int_equal(st, PNEU_OK);
      }
      for (size_t r = 0; r < tr.rows; ++r) {
        const double *row = pneu_trace_row(&tr, r);
        for (int col = PNEU_COL_P1; col <= PNEU_COL_P5; ++col) assert_lt(0, row[col]);
      }
      pneu_trace_free(&tr);
    }
  assert_true(stopped >= 1);
}

/* The reference examples run clean, and every row of their traces is inside the domain (with
 * the margins printed). */
static void reference_examples_run_clean(void **state) {
  (void)state;
  for (int level = 0; level < 2; ++level)
    for (int solver = 0; solver < 2; ++solver) {
      pneu_params p;
      load_example(&p, level ? "paper_circuit.json" : "paper.json");
      p.sim.solver = solver;
      pneu_trace tr;
      pneu_result r;
      run_cycle(&p, &tr, &r);
      assert_true(r.stopped);
      double p_min = INFINITY, p_max = 0, x_min = INFINITY, x_max = -INFINITY;
      for (size_t i = 0; i < tr.rows; ++i) {
        const double *row = pneu_trace_row(&tr, i);
        for (int col = PNEU_COL_P1; col <= PNEU_COL_PY; ++col) {
          p_min = fmin(p_min, row[col]);
          p_max = fmax(p_max, row[col]);
        }
        x_min = fmin(x_min, row[PNEU_COL_X]);
        x_max = fmax(x_max, row[PNEU_COL_X]);
        assert_lt(0, row[PNEU_COL_T1]);
        assert_lt(0, row[PNEU_COL_T2]);
      }
      print_message("%s %s: p in [%.4g, %.4g] Pa (bounds 0, %.4g), x in [%.4g, %.4g] m (bounds "
                    "%.4g, %.4g)\n",
                    level ? "circuit" : "program", solver ? "rk45" : "bdf", p_min, p_max,
                    100 * p.gas.p_supply, x_min, x_max, -p.cylinder.x01,
                    p.cylinder.stroke + p.cylinder.x02);
      assert_lt(0, p_min);
      assert_lt(p_max, 100 * p.gas.p_supply);
      assert_true(x_min >= -p.cylinder.x01 && x_max <= p.cylinder.stroke + p.cylinder.x02);
      pneu_trace_free(&tr);
    }
}

/* ---- parameters ---------------------------------------------------------------------------- */

static void expect_rejected(const pneu_params *p, const char *start) {
  pneu_error err;
  pneu_status st = pneu_params_validate(p, &err);
  if (st != PNEU_ECONSIST || strncmp(err.message, start, strlen(start)) != 0) {
    print_error("status %d, message \"%s\"; expected ECONSIST starting \"%s\"\n", st, err.message,
                start);
    fail();
  }
}

static void expect_valid(const pneu_params *p) {
  pneu_error err;
  if (pneu_params_validate(p, &err) != PNEU_OK) {
    print_error("rejected: %s\n", err.message);
    fail();
  }
}

static void dead_length_minimum(void **state) {
  (void)state;
  pneu_params p;
  pneu_params_default(&p);
  p.cylinder.x01 = p.cylinder.x02 = 1e-12;
  expect_rejected(&p, "cylinder.x01: 1e-12 m is below the smallest dead length, 1 % of "
                      "cylinder.bore (0.0004 m)");
  p.cylinder.x01 = 0.008;
  expect_rejected(&p, "cylinder.x02: 1e-12 m is below the smallest dead length");
  /* exactly 1 % of the bore is accepted, 0.1 % less is not */
  p.cylinder.x01 = p.cylinder.x02 = 0.01 * p.cylinder.bore;
  expect_valid(&p);
  p.cylinder.x02 = 0.999 * 0.01 * p.cylinder.bore;
  expect_rejected(&p, "cylinder.x02: ");
  /* the minimum follows the bore */
  p.cylinder.bore = 0.02;
  expect_valid(&p);
}

static void start_pressed_through_the_stop(void **state) {
  (void)state;
  pneu_params p;
  pneu_params_default(&p);
  p.carriage.F_ext = 1e5;
  expect_rejected(&p, "carriage.F_ext: 100000 N presses the carriage at rest 0.2 m into the low "
                      "end stop (net force 100000 N on carriage.stop_stiffness 500000 N/m), "
                      "beyond the dead length cylinder.x01 (0.008 m)");
  /* deflection F/c against x01 = 8 mm: 3960 N (7.92 mm) accepted, 4000 N (8 mm) not */
  p.carriage.F_ext = 3960;
  expect_valid(&p);
  p.carriage.F_ext = 4000;
  expect_rejected(&p, "carriage.F_ext: 4000 N presses the carriage at rest 0.008 m");
  /* a softer stop deflects more under the default 20 N */
  pneu_params_default(&p);
  p.carriage.stop_stiffness = 2000; /* 10 mm */
  expect_rejected(&p, "carriage.F_ext: 20 N presses the carriage at rest 0.01 m");
  /* a start in mid-stroke rests on no stop */
  pneu_params_default(&p);
  p.carriage.F_ext = 1e5;
  p.carriage.x_init = 0.2;
  expect_valid(&p);
}

static void unreachable_pressure_thresholds(void **state) {
  (void)state;
  pneu_params p;
  pneu_params_default(&p);
  const double span = p.gas.p_supply - p.gas.p_atm;
  p.brake.p_engage = span;
  expect_rejected(&p, "brake.p_engage: 498675 Pa must be < gas.p_supply - gas.p_atm (498675 Pa)");
  p.brake.type = PNEU_BRAKE_SPRING; /* p_engage is the pressure-applied brake's */
  expect_valid(&p);
  pneu_params_default(&p);
  p.brake.p_engage = 0.99 * span;
  expect_valid(&p);

  pneu_params_default(&p);
  p.control.dp_slow = span;
  expect_valid(&p); /* program level: the switch points are positions */
  p.control.level = PNEU_LEVEL_CIRCUIT;
  expect_rejected(&p, "control.dp_slow: 498675 Pa must be < gas.p_supply - gas.p_atm");
  p.control.dp_slow = 1e5;
  p.control.dp_brake = 6e5;
  expect_rejected(&p, "control.dp_brake: 600000 Pa must be < gas.p_supply - gas.p_atm");
  /* a lower supply moves the limit: 2 bar absolute leaves 98675 Pa */
  p.control.dp_brake = 1e5;
  p.gas.p_supply = 2e5;
  expect_rejected(&p, "control.dp_slow: 100000 Pa must be < gas.p_supply - gas.p_atm (98675 Pa)");
}

/* ---- the CLI ------------------------------------------------------------------------------ */

static int sh(const char *cmd) {
  int rc = system(cmd);
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

/* `check` and `run` on the three reported cases: exit 1, one line naming the bound. */
static void cli_cases(void **state) {
  (void)state;
  char dir[] = "/tmp/pneu_domain_XXXXXX";
  assert_non_null(mkdtemp(dir));
  static const struct {
    const char *cmd, *config, *want;
  } cases[] = {
      {"check", "{\"cylinder\": {\"x01\": 1e-12, \"x02\": 1e-12}}",
       "pneudrive: in.json:1:15: cylinder.x01: 1e-12 m is below the smallest dead length, 1 % of "
       "cylinder.bore (0.0004 m); a real cylinder's ports and cushions leave more"},
      {"check", "{\"carriage\": {\"F_ext\": \"100 kN\"}}",
       "pneudrive: in.json:1:15: carriage.F_ext: 100000 N presses the carriage at rest 0.2 m into "
       "the low end stop"},
      {"run", "{\"carriage\": {\"F_ext\": \"100 kN\"}}",
       "pneudrive: in.json:1:15: carriage.F_ext: 100000 N presses the carriage at rest 0.2 m"},
      {"run", "{\"control\": {\"level\": \"circuit\"}, \"carriage\": {\"F_ext\": \"-100 kN\"}}",
       "s: the state left its physical domain, bound p2 < 6e+07 Pa (100 x the supply "
       "gas.p_supply) broken; drive in phase A (accelerate)"},
  };
  for (size_t i = 0; i < sizeof cases / sizeof cases[0]; ++i) {
    char cmd[1024], path[128], line[2048] = {0};
    snprintf(path, sizeof path, "%s/in.json", dir);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs(cases[i].config, f);
    fclose(f);
    snprintf(cmd, sizeof cmd, "cd '%s' && '%s' %s in.json %s >stdout 2>stderr", dir, PNEU_CLI,
             cases[i].cmd, strcmp(cases[i].cmd, "run") == 0 ? "-o out.csv" : "");
    assert_int_equal(sh(cmd), 1);
    snprintf(path, sizeof path, "%s/stderr", dir);
    f = fopen(path, "r");
    assert_non_null(f);
    int lines = 0;
    char buf[2048];
    while (fgets(buf, sizeof buf, f)) {
      if (lines == 0) memcpy(line, buf, sizeof line);
      ++lines;
    }
    fclose(f);
    assert_int_equal(lines, 1);
    expect_in(line, cases[i].want);
    snprintf(path, sizeof path, "%s/out.csv", dir);
    assert_int_equal(access(path, F_OK), -1); /* nothing written */
  }
  char cmd[128];
  snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
  assert_int_equal(sh(cmd), 0);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(bounds_follow_layout),
      cmocka_unit_test(pull_through_the_high_stop),
      cmocka_unit_test(push_through_the_low_stop),
      cmocka_unit_test(loose_tolerances_stop_at_vacuum),
      cmocka_unit_test(reference_examples_run_clean),
      cmocka_unit_test(dead_length_minimum),
      cmocka_unit_test(start_pressed_through_the_stop),
      cmocka_unit_test(unreachable_pressure_thresholds),
      cmocka_unit_test(cli_cases),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
