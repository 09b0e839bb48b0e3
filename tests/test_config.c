/* Parameter files, --set overrides, unit strings and the JSON writer (src/io/config_*.c, jsonpos.c, units.c). */
#define _POSIX_C_SOURCE 200809L

#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "pneudrive/io.h"
#include "pneudrive/params.h"
#include "test_util.h"

/* Every field of a and b is identical (reals and table points compared exactly). */
static void assert_params_equal(const pneu_params *a, const pneu_params *b) {
  size_t count;
  const pneu_param_info *tab = pneu_param_table(&count);
  for (size_t i = 0; i < count; ++i) {
    const void *fa = (const char *)a + tab[i].offset, *fb = (const char *)b + tab[i].offset;
    if (tab[i].kind == PNEU_PARAM_REAL) {
      double x = *(const double *)fa, y = *(const double *)fb;
      if (!(x == y)) {
        print_error("%s: %.17g != %.17g\n", tab[i].key, x, y);
        fail();
      }
    } else if (tab[i].kind == PNEU_PARAM_ENUM) {
      if (*(const int *)fa != *(const int *)fb) {
        print_error("%s: %d != %d\n", tab[i].key, *(const int *)fa, *(const int *)fb);
        fail();
      }
    } else {
      const pneu_table *ta = fa, *tb = fb;
      assert_int_equal(ta->n, tb->n);
      for (int k = 0; k < ta->n; ++k) {
        if (!(ta->x[k] == tb->x[k] && ta->y[k] == tb->y[k])) {
          print_error("%s point %d differs\n", tab[i].key, k + 1);
          fail();
        }
      }
    }
  }
}

static void assert_one_line(const pneu_error *err) {
  assert_true(err->message[0] != '\0');
  assert_null(strchr(err->message, '\n'));
  assert_null(strchr(err->message, '\r'));
}

/* Load text over the defaults; expect status `code` and each of the NULL-terminated needles. */
static void expect_load(const char *text, size_t len, pneu_status code, ...) {
  pneu_params p, before;
  pneu_error err;
  pneu_params_default(&p);
  before = p;
  pneu_status st = pneu_params_load_string(&p, text, len, "t.json", &err);
  if (st != code) {
    print_error("status %d (%s), expected %d for\n%.*s\nmessage: %s\n", st, pneu_strerror(st), code,
                (int)(len > 300 ? 300 : len), text, err.message);
    fail();
  }
  if (code == PNEU_OK) return;
  if (getenv("PNEU_TEST_VERBOSE")) print_message("%s\n", err.message);
  assert_int_equal(err.code, code);
  assert_one_line(&err);
  va_list ap;
  va_start(ap, code);
  for (const char *needle; (needle = va_arg(ap, const char *));) {
    if (!strstr(err.message, needle)) {
      print_error("message \"%s\" lacks \"%s\"\n", err.message, needle);
      fail();
    }
  }
  va_end(ap);
  assert_params_equal(&p, &before); /* all-or-nothing */
}

#define EXPECT(text, code, ...) expect_load(text, strlen(text), code, __VA_ARGS__, (const char *)NULL)

static void expect_set(const char *assignment, pneu_status code, const char *needle) {
  pneu_params p, before;
  pneu_error err;
  pneu_params_default(&p);
  before = p;
  pneu_status st = pneu_params_set(&p, assignment, &err);
  if (getenv("PNEU_TEST_VERBOSE")) print_message("%s\n", err.message);
  if (st != code || !strstr(err.message, needle)) {
    print_error("--set %s: status %d, expected %d; message \"%s\" should contain \"%s\"\n",
                assignment, st, code, err.message, needle);
    fail();
  }
  assert_one_line(&err);
  assert_params_equal(&p, &before);
}

/* ------------------------------------------------------------------------------------------ */

static void test_units(void **state) {
  (void)state;
  pneu_error err;
  double v = 0;
  assert_int_equal(pneu_units_convert("6 bar", "Pa", 0, 101325, &v, &err), PNEU_OK);
  assert_rel(v, 6e5, 1e-12);
  assert_int_equal(pneu_units_convert("40 mm", "m", 0, 0, &v, &err), PNEU_OK);
  assert_rel(v, 0.04, 1e-12);
  assert_int_equal(pneu_units_convert("20 degC", "K", 0, 0, &v, &err), PNEU_OK);
  assert_rel(v, 293.15, 1e-12);
  assert_int_equal(pneu_units_convert("20 °C", "K", 0, 0, &v, &err), PNEU_OK);
  assert_rel(v, 293.15, 1e-12);
  assert_int_equal(pneu_units_convert("500 l/min", "m^3/s", 0, 0, &v, &err), PNEU_OK);
  assert_rel(v, 500e-3 / 60, 1e-12);
  assert_int_equal(pneu_units_convert("5 bar gauge", "Pa", 1, 101325, &v, &err), PNEU_OK);
  assert_rel(v, 5e5 + 101325, 1e-12);
  assert_int_equal(pneu_units_convert("6 bar abs", "Pa", 1, 101325, &v, &err), PNEU_OK);
  assert_rel(v, 6e5, 1e-12);
  /* datasheet gauge units (issue 27): the same value as "... gauge", p_atm added */
  static const struct { const char *text; double gauge_pa; } marked[] = {
      {"6 barg", 6e5},        {"6 BARG", 6e5},         {"6 bar(g)", 6e5},
      {"600 mbarg", 6e4},     {"87 psig", 87 * 6894.757293168361}, {"500 kPag", 5e5},
      {"500 kPa(g)", 5e5},    {"0.5 MPag", 5e5},       {"500 kPa gauge", 5e5}};
  for (size_t i = 0; i < sizeof marked / sizeof marked[0]; ++i) {
    v = -1;
    assert_int_equal(pneu_units_convert(marked[i].text, "Pa", 1, 101325, &v, &err), PNEU_OK);
    assert_rel(v, marked[i].gauge_pa + 101325, 1e-12);
    assert_int_equal(pneu_units_convert(marked[i].text, "Pa", 0, 101325, &v, &err), PNEU_EUNIT);
    assert_non_null(strstr(err.message, "not allowed here (only for absolute pressures)"));
  }
  /* "kg" ends in g but is no gauge mark; "6 barg abs" is not both */
  assert_int_equal(pneu_units_convert("1500 g", "kg", 0, 0, &v, &err), PNEU_OK);
  assert_rel(v, 1.5, 1e-12);
  assert_int_equal(pneu_units_convert("6 barg abs", "Pa", 1, 101325, &v, &err), PNEU_EUNIT);
  assert_int_equal(pneu_units_convert("1e-3 m^2", "m^2", 0, 0, &v, &err), PNEU_OK);
  assert_rel(v, 1e-3, 1e-12);
  assert_int_equal(pneu_units_convert("12 cm²", "m^2", 0, 0, &v, &err), PNEU_OK);
  assert_rel(v, 12e-4, 1e-12);
  assert_int_equal(pneu_units_convert("320 N.s/m", "N.s/m", 0, 0, &v, &err), PNEU_OK);
  assert_rel(v, 320, 1e-12);
  assert_int_equal(pneu_units_convert("3.2 N.s/cm", "N.s/m", 0, 0, &v, &err), PNEU_OK);
  assert_rel(v, 320, 1e-12);
  assert_int_equal(pneu_units_convert(" 6 ", "Pa", 0, 0, &v, &err), PNEU_OK); /* bare: SI */
  assert_rel(v, 6, 1e-15);
  assert_int_equal(pneu_units_convert("50 %", "1", 0, 0, &v, &err), PNEU_OK);
  assert_rel(v, 0.5, 1e-12);
  assert_int_equal(pneu_units_convert("0.4 1", "", 0, 0, &v, &err), PNEU_OK);
  assert_rel(v, 0.4, 1e-12);
  assert_int_equal(pneu_units_convert("1.5e3 g", "kg", 0, 0, &v, &err), PNEU_OK);
  assert_rel(v, 1.5, 1e-12);

  /* failures */
  v = -1;
  assert_int_equal(pneu_units_convert("40 kg", "m", 0, 0, &v, &err), PNEU_EUNIT);
  assert_non_null(strstr(err.message, "unit \"kg\" is not a length; expected a unit convertible to m"));
  assert_rel(v, -1, 0); /* untouched */
  assert_int_equal(pneu_units_convert("6 bar", "K", 0, 0, &v, &err), PNEU_EUNIT);
  assert_non_null(strstr(err.message, "not a temperature"));
  assert_int_equal(pneu_units_convert("20 C", "K", 0, 0, &v, &err), PNEU_EUNIT); /* coulomb */
  assert_int_equal(pneu_units_convert("3 m", "1", 0, 0, &v, &err), PNEU_EUNIT);
  assert_non_null(strstr(err.message, "not dimensionless"));
  assert_int_equal(pneu_units_convert("5 bar gauge", "Pa", 0, 101325, &v, &err), PNEU_EUNIT);
  assert_non_null(strstr(err.message, "gauge"));
  assert_int_equal(pneu_units_convert("5 furlongz", "m", 0, 0, &v, &err), PNEU_EUNIT);
  assert_non_null(strstr(err.message, "\"furlongz\""));
  assert_int_equal(pneu_units_convert("mm", "m", 0, 0, &v, &err), PNEU_EPARSE);
  assert_int_equal(pneu_units_convert("", "m", 0, 0, &v, &err), PNEU_EPARSE);
  assert_int_equal(pneu_units_convert("NaN", "m", 0, 0, &v, &err), PNEU_ERANGE);
  assert_int_equal(pneu_units_convert("-inf mm", "m", 0, 0, &v, &err), PNEU_ERANGE);
  assert_int_equal(pneu_units_convert("1e999 mm", "m", 0, 0, &v, &err), PNEU_ERANGE);
  assert_int_equal(pneu_units_convert("0x10 m", "m", 0, 0, &v, &err), PNEU_EUNIT);
  assert_int_equal(pneu_units_convert("40 2 mm", "m", 0, 0, &v, &err), PNEU_EUNIT);
  assert_int_equal(pneu_units_convert("5 mm gauge", "m", 1, 0, &v, &err), PNEU_EUNIT);
  assert_rel(v, -1, 0);
}

static void test_defaults_roundtrip(void **state) {
  (void)state;
  pneu_params p, q;
  pneu_error err;
  pneu_params_default(&p);
  char *buf = NULL;
  size_t len = 0;
  FILE *f = open_memstream(&buf, &len);
  assert_non_null(f);
  assert_int_equal(pneu_params_write_json(&p, f, &err), PNEU_OK);
  fclose(f);
  assert_non_null(strstr(buf, "\"cylinder\": {"));
  assert_non_null(strstr(buf, "\"level\": \"program\""));
  assert_non_null(strstr(buf, "\"nozzle1_area\": [["));
  /* load over something different: every value must come from the file */
  memset(&q, 0, sizeof q);
  pneu_params_default(&q);
  assert_int_equal(pneu_params_set(&q, "cylinder.bore=55 mm", &err), PNEU_OK);
  assert_int_equal(pneu_params_set(&q, "control.level=circuit", &err), PNEU_OK);
  assert_int_equal(pneu_params_set(&q, "valve.nozzle2_area=[[0, 1e-6]]", &err), PNEU_OK);
  pneu_status st = pneu_params_load_string(&q, buf, len, "defaults.json", &err);
  if (st != PNEU_OK) print_error("%s\n", err.message);
  assert_int_equal(st, PNEU_OK);
  assert_params_equal(&p, &q);
  free(buf);
}

static void test_changed_roundtrip_file(void **state) {
  (void)state;
  pneu_params p, q;
  pneu_error err;
  pneu_params_default(&p);
  const char *sets[] = {
      "cylinder.bore=\"32 mm\"",
      "carriage.mass = 7.123456789012345",
      "carriage.F_ext=-12.5 N",
      "control.level=circuit",
      "brake.type='spring'",
      "sim.solver=rk45",
      "gas.thermal=isothermal",
      "valve.supply.law=iso6358",
      "valve.supply.C=1.7e-9",
      "initial.p1=2 bar gauge",
      "gas.T_supply=20 degC",
      "valve.nozzle1_area=[[0, 3.1e-6], [0.1, \"3 mm^2\"], [\"200 mm\", 1e-7], [0.30000000000000004, 0]]",
  };
  for (size_t i = 0; i < sizeof sets / sizeof sets[0]; ++i) {
    pneu_status st = pneu_params_set(&p, sets[i], &err);
    if (st != PNEU_OK) print_error("--set %s: %s\n", sets[i], err.message);
    assert_int_equal(st, PNEU_OK);
  }
  assert_rel(p.cylinder.bore, 0.032, 1e-12);
  assert_int_equal(p.control.level, PNEU_LEVEL_CIRCUIT);
  assert_int_equal(p.brake.type, PNEU_BRAKE_SPRING);
  assert_int_equal(p.sim.solver, 1);
  assert_rel(p.initial.p1, 2e5 + p.gas.p_atm, 1e-12);
  assert_rel(p.gas.T_supply, 293.15, 1e-12);
  assert_int_equal(p.valve.nozzle1_area.n, 4);
  assert_rel(p.valve.nozzle1_area.y[1], 3e-6, 1e-12);
  assert_rel(p.valve.nozzle1_area.x[2], 0.2, 1e-12);

  char path[] = "/tmp/pneu_test_config_XXXXXX";
  int fd = mkstemp(path);
  assert_true(fd >= 0);
  FILE *f = fdopen(fd, "w");
  assert_non_null(f);
  assert_int_equal(pneu_params_write_json(&p, f, &err), PNEU_OK);
  assert_int_equal(fclose(f), 0);
  pneu_params_default(&q);
  pneu_status st = pneu_params_load_file(&q, path, &err);
  if (st != PNEU_OK) print_error("%s\n", err.message);
  assert_int_equal(st, PNEU_OK);
  assert_params_equal(&p, &q);
  unlink(path);

  /* a missing file */
  st = pneu_params_load_file(&q, "/nonexistent/dir/p.json", &err);
  assert_int_equal(st, PNEU_EIO);
  assert_non_null(strstr(err.message, "/nonexistent/dir/p.json: cannot open: No such file"));
}

static void test_good_file(void **state) {
  (void)state;
  const char *text =
      "{\n"
      "  \"$comment\": \"reference drive\",\n"
      "  \"description\": \"test\",\n"
      "  \"_note\": [1, {\"x\": true}],\n"
      "  \"cylinder\": {\"bore\": \"40 mm\", \"stroke\": 0.4, \"_why\": null},\n"
      "  \"gas\": {\"p_supply\": \"5 bar gauge\", \"p_atm\": \"1 bar\", \"T_supply\": \"20 degC\"},\n"
      "  \"carriage\": {\"mass\": 6, \"k_visc\": \"320 N.s/m\"},\n"
      "  \"control\": {\"level\": \"circuit\", \"spool2\": {\"mass\": \"50 g\"}},\n"
      "  \"valve\": {\"supply\": {\"law\": \"nozzle\", \"d\": \"6 mm\"},\n"
      "            \"nozzle2_area\": [[0, 5e-5], [0.36, 5e-5], [0.363, 5e-7]]}\n"
      "}\n";
  pneu_params p;
  pneu_error err;
  pneu_params_default(&p);
  pneu_status st = pneu_params_load_string(&p, text, strlen(text), "good.json", &err);
  if (st != PNEU_OK) print_error("%s\n", err.message);
  assert_int_equal(st, PNEU_OK);
  assert_rel(p.cylinder.bore, 0.04, 1e-12);
  assert_rel(p.gas.p_atm, 1e5, 1e-12);
  assert_rel(p.gas.p_supply, 6e5, 1e-12); /* gauge relative to the file's p_atm */
  assert_rel(p.gas.T_supply, 293.15, 1e-12);
  assert_rel(p.carriage.k_visc, 320, 1e-12);
  assert_rel(p.control.spool2.mass, 0.05, 1e-12);
  assert_int_equal(p.control.level, PNEU_LEVEL_CIRCUIT);
  assert_int_equal(p.valve.supply.law, PNEU_FLOW_NOZZLE);
  assert_int_equal(p.valve.nozzle2_area.n, 3);
  assert_rel(p.valve.nozzle2_area.x[2], 0.363, 1e-12);
  assert_string_equal(err.message, "");
}

static void test_bad_files(void **state) {
  (void)state;
  /* structure */
  EXPECT("", PNEU_EPARSE, "t.json:1:1: ", "empty file");
  EXPECT("  \n\t\n", PNEU_EPARSE, "t.json:1:1: ", "white space");
  EXPECT("hello", PNEU_EPARSE, "t.json:1:", "invalid JSON");
  EXPECT("{\"cylinder\": {\"bore\": 0.04,}}", PNEU_EPARSE, "t.json:1:28: ", "invalid JSON");
  EXPECT("{\"cylinder\":\n  {\"bore\": 0.04}\n", PNEU_EPARSE, "t.json:3:", "invalid JSON");
  EXPECT("\xEF\xBB\xBF{}", PNEU_EPARSE, "t.json:1:1: ", "byte order mark");
  EXPECT("\n  [1, 2]", PNEU_ETYPE, "t.json:2:3: ", "top level, got array");
  EXPECT("\"just text\"", PNEU_ETYPE, "t.json:1:1: ", "got string");
  EXPECT("{\"cylinder\": {\"bore\": 1e999}}", PNEU_EPARSE, "t.json:1:", "overflow");
  EXPECT("{\"cylinder\": {\"bore\": 123456789012345678901234567890}}", PNEU_EPARSE, "t.json:1:",
         "too big integer");
  EXPECT("{\"cylinder\": {\"bore\": NaN}}", PNEU_EPARSE, "t.json:1:", "invalid JSON");
  EXPECT("{\"a\": \"\\u0000\"}", PNEU_EPARSE, "t.json:1:", "invalid JSON");
  EXPECT("{\"a\": \"\xff\"}", PNEU_EPARSE, "t.json:1:", "invalid JSON");
  {
    size_t n = 5000;
    char *deep = malloc(2 * n + 16);
    assert_non_null(deep);
    strcpy(deep, "{\"_x\": ");
    size_t k = strlen(deep);
    for (size_t i = 0; i < n; ++i) deep[k++] = '[';
    for (size_t i = 0; i < n; ++i) deep[k++] = ']';
    deep[k++] = '}';
    deep[k] = '\0';
    expect_load(deep, k, PNEU_ELIMIT, "t.json:1:39: nested deeper than 32 levels", (const char *)NULL);
    free(deep);
  }

  /* keys */
  EXPECT("{\n  \"cylinder\": {\n    \"bore\": 0.04,\n    \"bore\": 0.05\n  }\n}", PNEU_EKEY,
         "t.json:4:5: duplicate key \"bore\"", "first given at 3:5");
  EXPECT("{\"cylinder\": {}, \"carriage\": {}, \"cylinder\": {}}", PNEU_EKEY,
         "t.json:1:34: duplicate key \"cylinder\"");
  EXPECT("{\"cylinder\": {\"bore\": 1, \"b\\u006fre\": 2}}", PNEU_EKEY, "t.json:1:26: duplicate key \"bore\"");
  EXPECT("{\n  \"cylinder\": {\"bor\": 0.04}\n}", PNEU_EKEY, "t.json:2:16: cylinder.bor: unknown key",
         "did you mean \"cylinder.bore\"");
  EXPECT("{\"cylindre\": {\"bore\": 0.04}}", PNEU_EKEY, "t.json:1:2: cylindre: unknown key",
         "did you mean \"cylinder\"");
  EXPECT("{\"cylinder\": {\"mass\": 6}}", PNEU_EKEY, "t.json:1:15: cylinder.mass: unknown key",
         "carriage.mass");
  EXPECT("{\"cylinder.bore\": 0.04}", PNEU_EKEY, "t.json:1:2: cylinder.bore: unknown key", "nested");
  EXPECT("{\"cylinder\": {\"$comment\": 5}}", PNEU_ETYPE, "t.json:1:15: cylinder.$comment:",
         "must be a string");
  EXPECT("{\"cylinder\": {\"description\": \"x\"}}", PNEU_EKEY, "cylinder.description: unknown key");
  EXPECT("{\"_c\": \"ПЦ1 цилиндр\", \"cylinder\": {\"zzz\": 1}}", PNEU_EKEY,
         "t.json:1:36: cylinder.zzz: unknown key");

  /* types */
  EXPECT("{\"cylinder\": {\"bore\": true}}", PNEU_ETYPE,
         "t.json:1:15: cylinder.bore: expected a number or a \"<number> <unit>\" string, got boolean");
  EXPECT("{\"cylinder\": {\"bore\": [0.04]}}", PNEU_ETYPE,
         "t.json:1:15: cylinder.bore: expected a number or a \"<number> <unit>\" string, got array");
  EXPECT("{\"cylinder\": {\"bore\": null}}", PNEU_ETYPE, "cylinder.bore:", "got null");
  EXPECT("{\"cylinder\": 0.04}", PNEU_ETYPE, "t.json:1:2: cylinder: expected an object", "got number");
  EXPECT("{\"valve\": {\"supply\": {\"law\": 1}}}", PNEU_ETYPE, "t.json:1:23: valve.supply.law:",
         "\"quadratic\", \"iso6358\" or \"nozzle\"");

  /* values and units */
  EXPECT("{\n  \"cylinder\": {\n    \"bore\": \"NaN\"\n  }\n}", PNEU_ERANGE,
         "t.json:3:5: cylinder.bore: ", "not a finite number");
  EXPECT("{\"cylinder\": {\"bore\": \"1e999 mm\"}}", PNEU_ERANGE, "t.json:1:15: cylinder.bore: ",
         "overflows");
  EXPECT("{\"carriage\": {\"mass\": -1}}", PNEU_ERANGE,
         "t.json:1:15: carriage.mass: -1 is out of range [0.001, 10000] kg");
  EXPECT("{\"cylinder\": {\"bore\": \"0 mm\"}}", PNEU_ERANGE,
         "t.json:1:15: cylinder.bore: 0 (\"0 mm\") is out of range [0.001, 1] m");
  EXPECT("{\"cylinder\": {\"bore\": \"40 kg\"}}", PNEU_EUNIT,
         "t.json:1:15: cylinder.bore: unit \"kg\" is not a length; expected a unit convertible to m");
  EXPECT("{\"gas\": {\"p_supply\": \"6 barz\"}}", PNEU_EUNIT, "t.json:1:10: gas.p_supply: unit \"barz\"");
  EXPECT("{\"gas\": {\"p_atm\": \"0 bar gauge\"}}", PNEU_EUNIT, "gas.p_atm:", "gauge");
  EXPECT("{\"control\": {\"dp_slow\": \"0.3 bar gauge\"}}", PNEU_EUNIT, "control.dp_slow:", "gauge");
  EXPECT("{\"cylinder\": {\"bore\": \"forty mm\"}}", PNEU_EPARSE, "cylinder.bore:", "number");
  EXPECT("{\"control\": {\"level\": \"fast\"}}", PNEU_ERANGE,
         "t.json:1:14: control.level: unknown value \"fast\"; expected \"program\" or \"circuit\"");
  EXPECT("{\"control\": {\"level\": \"Program\"}}", PNEU_ERANGE, "control.level: unknown value");

  /* tables */
  EXPECT("{\"valve\": {\"nozzle1_area\": [[0, 1e-6], [0.2, 1e-6],\n   [0.1, 1e-6]]}}", PNEU_ECONSIST,
         "t.json:2:5: valve.nozzle1_area: point 3: x = 0.1 is not greater than the previous x = 0.2");
  EXPECT("{\"valve\": {\"nozzle1_area\": [[0, 1e-6], [0, 1e-6]]}}", PNEU_ECONSIST,
         "valve.nozzle1_area: point 2:");
  {
    char big[1024];
    strcpy(big, "{\"valve\": {\"nozzle1_area\": [");
    for (int i = 0; i <= PNEU_TABLE_MAX; ++i)
      sprintf(big + strlen(big), "%s[%d, 1e-6]", i ? ", " : "", i);
    strcat(big, "]}}");
    expect_load(big, strlen(big), PNEU_ERANGE, "valve.nozzle1_area: 17 points; at most 16",
                "t.json:1:", (const char *)NULL);
  }
  EXPECT("{\"valve\": {\"nozzle1_area\": []}}", PNEU_ERANGE, "t.json:1:12: valve.nozzle1_area: empty table");
  EXPECT("{\"valve\": {\"nozzle1_area\": [[0, 1e-6], [0.1]]}}", PNEU_ETYPE,
         "t.json:1:40: valve.nozzle1_area: point 2: expected an [x, y] pair, got an array of 1 value");
  EXPECT("{\"valve\": {\"nozzle1_area\": [0, 1e-6]}}", PNEU_ETYPE, "point 1: expected an [x, y] pair, got number");
  EXPECT("{\"valve\": {\"nozzle1_area\": [[0, -1e-6]]}}", PNEU_ERANGE,
         "t.json:1:33: valve.nozzle1_area: point 1: y = -1e-06 is out of range [0, 1] m^2");
  EXPECT("{\"valve\": {\"nozzle1_area\": [[\"0 kg\", 1e-6]]}}", PNEU_EUNIT,
         "t.json:1:30: valve.nozzle1_area: point 1: unit \"kg\" is not a length");
  EXPECT("{\"valve\": {\"nozzle1_area\": [[0, true]]}}", PNEU_ETYPE, "point 1: expected a number");
  EXPECT("{\"valve\": {\"nozzle1_area\": {\"x\": 0}}}", PNEU_ETYPE, "expected a table [[x, y], ...], got object");

  /* cross-parameter validation, located at the key it names */
  EXPECT("{\n \"control\": {\n  \"x_slow\": 0.37\n }\n}", PNEU_ECONSIST, "t.json:3:3: control.x_slow");
  EXPECT("{\"carriage\": {\"F_static\": 1}}", PNEU_ECONSIST, "t.json:1:15: carriage.F_static");
  EXPECT("{\"cylinder\": {\"stroke\": 0.2}}", PNEU_ECONSIST, "t.json:", "cylinder.stroke");
}

static void test_set(void **state) {
  (void)state;
  pneu_params p;
  pneu_error err;
  pneu_params_default(&p);
  assert_int_equal(pneu_params_set(&p, "cylinder.bore=40 mm", &err), PNEU_OK);
  assert_rel(p.cylinder.bore, 0.04, 1e-12);
  assert_int_equal(pneu_params_set(&p, "cylinder.bore=\"50 mm\"", &err), PNEU_OK);
  assert_rel(p.cylinder.bore, 0.05, 1e-12);
  assert_int_equal(pneu_params_set(&p, " cylinder.stroke = 0.5 ", &err), PNEU_OK);
  assert_rel(p.cylinder.stroke, 0.5, 0);
  assert_int_equal(pneu_params_set(&p, "control.level=\"circuit\"", &err), PNEU_OK);
  assert_int_equal(p.control.level, PNEU_LEVEL_CIRCUIT);
  assert_int_equal(pneu_params_set(&p, "gas.p_atm=1 bar", &err), PNEU_OK);
  assert_int_equal(pneu_params_set(&p, "initial.p2=0.5 bar gauge", &err), PNEU_OK);
  assert_rel(p.initial.p2, 1.5e5, 1e-12);
  assert_int_equal(pneu_params_set(&p, "valve.nozzle2_area=[[0, 1e-6], [0.1, 2e-6]]", &err),
                   PNEU_OK);
  assert_int_equal(p.valve.nozzle2_area.n, 2);
  assert_rel(p.valve.nozzle2_area.y[1], 2e-6, 0);

  expect_set("cylinder.bor=0.04", PNEU_EKEY, "--set cylinder.bor: unknown key (did you mean \"cylinder.bore\"?)");
  expect_set("nothing=1", PNEU_EKEY, "--set nothing: unknown key");
  expect_set("cylinder=0.04", PNEU_EKEY, "--set cylinder: is a section");
  expect_set("cylinder.bore", PNEU_EINVAL, "--set cylinder.bore: expected key.path=value");
  expect_set("=3", PNEU_EINVAL, "expected key.path=value");
  expect_set("cylinder.bore=", PNEU_EPARSE, "--set cylinder.bore: empty value");
  expect_set("cylinder.bore=abc", PNEU_EPARSE, "--set cylinder.bore: ");
  expect_set("cylinder.bore=40 kg", PNEU_EUNIT,
             "--set cylinder.bore: unit \"kg\" is not a length; expected a unit convertible to m");
  expect_set("cylinder.bore=-1 mm", PNEU_ERANGE, "--set cylinder.bore: -0.001 (\"-1 mm\") is out of range [0.001, 1] m");
  expect_set("cylinder.bore=nan", PNEU_ERANGE, "--set cylinder.bore: ");
  expect_set("cylinder.bore=1e999", PNEU_ERANGE, "--set cylinder.bore: ");
  expect_set("cylinder.bore=true", PNEU_ETYPE, "--set cylinder.bore: expected a number");
  expect_set("cylinder.bore=[1]", PNEU_ETYPE, "got array");
  expect_set("control.level=fast", PNEU_ERANGE, "--set control.level: unknown value \"fast\"");
  expect_set("control.level=1", PNEU_ETYPE, "--set control.level: expected \"program\" or \"circuit\", got number");
  expect_set("valve.nozzle1_area=[[0, 1e-6], [0.1", PNEU_EPARSE, "--set valve.nozzle1_area: not a JSON table");
  expect_set("valve.nozzle1_area=[[0.2, 1e-6], [0.1, 1e-6]]", PNEU_ECONSIST, "--set valve.nozzle1_area: point 2:");
  expect_set("valve.nozzle1_area=0.1", PNEU_ETYPE, "--set valve.nozzle1_area: expected a table");
  expect_set("gas.p_atm=1 bar gauge", PNEU_EUNIT, "--set gas.p_atm: ");
}

static void test_write_errors(void **state) {
  (void)state;
  pneu_params p;
  pneu_error err;
  pneu_params_default(&p);
  FILE *f = fopen("/dev/full", "w");
  if (f) {
    assert_int_equal(pneu_params_write_json(&p, f, &err), PNEU_EIO);
    assert_non_null(strstr(err.message, "No space left"));
    fclose(f);
  }
  char *buf = NULL;
  size_t len = 0;
  f = open_memstream(&buf, &len);
  assert_non_null(f);
  p.cylinder.bore = NAN;
  assert_int_equal(pneu_params_write_json(&p, f, &err), PNEU_ERANGE);
  assert_non_null(strstr(err.message, "cylinder.bore"));
  fclose(f);
  free(buf);
  assert_int_equal(pneu_params_write_json(NULL, stdout, &err), PNEU_EINVAL);
}

/* Issue 11 item 7: udunits2 calls reciprocal units convertible (kg^-1 to kg by x -> 1/x); a unit
 * must convert by a positive scale and offset. */
static void test_reciprocal_units(void **state) {
  (void)state;
  pneu_error err;
  static const struct {
    const char *text, *unit, *given;
  } bad[] = {{"20000 kg^-1", "kg", "kg^-1"}, {"2 Hz", "s", "Hz"},   {"1e-6 Pa^-1", "Pa", "Pa^-1"},
             {"2 s/m", "m/s", "s/m"},       {"3 m-1", "m", "m-1"}, {"1 bar^-1", "Pa", "bar^-1"},
             {"5 s-1", "s", "s-1"},            {"2 s.m^-1", "m/s", "s.m^-1"}};
  for (size_t i = 0; i < sizeof bad / sizeof bad[0]; ++i) {
    double v = -7;
    char want[160];
    snprintf(want, sizeof want, "unit \"%s\" is the reciprocal of %s", bad[i].given, bad[i].unit);
    assert_int_equal(pneu_units_convert(bad[i].text, bad[i].unit, 0, 0, &v, &err), PNEU_EUNIT);
    if (!strstr(err.message, want) || !strstr(err.message, "expected a unit convertible to")) {
      print_error("\"%s\" to %s: message \"%s\" lacks \"%s\"\n", bad[i].text, bad[i].unit,
                  err.message, want);
      fail();
    }
    assert_rel(v, -7, 0); /* untouched */
  }
  /* affine and scaled units still convert, increasing */
  double v = 0;
  assert_int_equal(pneu_units_convert("-40 degF", "K", 0, 0, &v, &err), PNEU_OK);
  assert_rel(v, 233.15, 1e-12);
  assert_int_equal(pneu_units_convert("3.6 km/h", "m/s", 0, 0, &v, &err), PNEU_OK);
  assert_rel(v, 1.0, 1e-12);
  assert_int_equal(pneu_units_convert("2 ms", "s", 0, 0, &v, &err), PNEU_OK);
  assert_rel(v, 2e-3, 1e-12);
  assert_int_equal(pneu_units_convert("2 s^-1.s^2", "s", 0, 0, &v, &err), PNEU_OK);
  assert_rel(v, 2, 1e-12);
  /* in a file and with --set: located, naming the key */
  EXPECT("{\"carriage\": {\"mass\": \"20000 kg^-1\"}}", PNEU_EUNIT,
         "t.json:1:15: carriage.mass: unit \"kg^-1\" is the reciprocal of kg (a mass); expected a "
         "unit convertible to kg");
  EXPECT("{\"gas\": {\"p_supply\": \"1e-6 Pa^-1\"}}", PNEU_EUNIT,
         "t.json:1:10: gas.p_supply: unit \"Pa^-1\" is the reciprocal of Pa (a pressure)");
  EXPECT("{\"valve\": {\"nozzle1_area\": [[\"2 m^-1\", 1e-6]]}}", PNEU_EUNIT,
         "t.json:1:30: valve.nozzle1_area: point 1: unit \"m^-1\" is the reciprocal of m");
  expect_set("sim.t_end=2 Hz", PNEU_EUNIT, "--set sim.t_end: unit \"Hz\" is the reciprocal of s");
}

/* sim.pressure_reference = "gauge" (issue 27): every absolute pressure typed without a gauge or
 * absolute mark of its own is gauge (p_atm, the file's, added), a marked one is as marked, a
 * pressure difference is unchanged; --set after the file reads the same way; the writer's file
 * (SI, absolute) says "absolute" and reads back to the same values. */
static void test_pressure_reference(void **state) {
  (void)state;
  const char *text =
      "{\"gas\": {\"p_supply\": \"5 bar\", \"p_atm\": \"1 bar\"},\n"
      " \"initial\": {\"p1\": 20000, \"p2\": \"1.5 bar abs\", \"p_sensor\": \"2 barg\"},\n"
      " \"control\": {\"dp_slow\": \"0.3 bar\"},\n"
      " \"sim\": {\"pressure_reference\": \"gauge\"}}\n";
  pneu_params p, q;
  pneu_error err;
  pneu_params_default(&p);
  pneu_status st = pneu_params_load_string(&p, text, strlen(text), "ref.json", &err);
  if (st != PNEU_OK) print_error("%s\n", err.message);
  assert_int_equal(st, PNEU_OK);
  assert_int_equal(p.sim.pressure_reference, 1);
  assert_rel(p.gas.p_supply, 6e5, 1e-12);        /* "5 bar": gauge, the file's p_atm 1 bar */
  assert_rel(p.initial.p1, 1.2e5, 1e-12);        /* a bare number: Pa gauge */
  assert_rel(p.initial.p2, 1.5e5, 1e-12);        /* its own mark: absolute */
  assert_rel(p.initial.p_sensor, 3e5, 1e-12);    /* its own mark: gauge, once */
  assert_rel(p.control.dp_slow, 0.3e5, 1e-12);   /* a difference: as typed */
  assert_rel(p.gas.p_atm, 1e5, 1e-12);           /* the reference itself: absolute */
  assert_int_equal(pneu_params_set(&p, "gas.p_supply=4 bar", &err), PNEU_OK);
  assert_rel(p.gas.p_supply, 5e5, 1e-12);
  assert_int_equal(pneu_params_set(&p, "sim.pressure_reference=absolute", &err), PNEU_OK);
  assert_int_equal(pneu_params_set(&p, "gas.p_supply=4 bar", &err), PNEU_OK);
  assert_rel(p.gas.p_supply, 4e5, 1e-12);
  assert_int_equal(pneu_params_set(&p, "sim.pressure_reference=gauge", &err), PNEU_OK);
  char path[] = "/tmp/pneu_ref_XXXXXX";
  int fd = mkstemp(path);
  assert_true(fd >= 0);
  FILE *f = fdopen(fd, "w");
  assert_non_null(f);
  assert_int_equal(pneu_params_write_json(&p, f, &err), PNEU_OK);
  fclose(f);
  pneu_params_default(&q);
  st = pneu_params_load_file(&q, path, &err);
  unlink(path);
  assert_int_equal(st, PNEU_OK);
  assert_int_equal(q.sim.pressure_reference, 0);
  q.sim.pressure_reference = 1;
  assert_params_equal(&p, &q);
  /* the default reads as the article: absolute */
  pneu_params_default(&q);
  assert_int_equal(q.sim.pressure_reference, 0);
  assert_int_equal(pneu_params_set(&q, "gas.p_supply=5 bar", &err), PNEU_OK);
  assert_rel(q.gas.p_supply, 5e5, 1e-12);
}

/* pneu_params_edit_file (tune/fit -o, issue 27): a changed value is replaced where it stands in
 * its unit, a bare number stays SI, an absent key is added in its display unit; every other
 * byte of the file is kept, and the edited file reads back to the changed values exactly. */
static void test_edit_in_place(void **state) {
  (void)state;
  const char *text =
      "{\n"
      "  \"_note\": \"my drive, datasheet units\",\n"
      "  \"cylinder\": {\"bore\": \"40 mm\",   \"stroke\": 0.4},\n"
      "  \"gas\": {\"p_supply\": \"5 bar gauge\"},\n"
      "  \"control\": {\n"
      "    \"x_slow\": \"310 mm\",\n"
      "    \"x_close\": 0.363\n"
      "  }\n"
      "}\n";
  char path[] = "/tmp/pneu_edit_XXXXXX";
  int fd = mkstemp(path);
  assert_true(fd >= 0);
  assert_int_equal(write(fd, text, strlen(text)), (ssize_t)strlen(text));
  close(fd);
  pneu_params p, q;
  pneu_error err;
  pneu_params_default(&p);
  assert_int_equal(pneu_params_load_file(&p, path, &err), PNEU_OK);
  p.control.x_slow = 0.31393587189176213;   /* in mm in the file */
  p.cylinder.stroke = 0.41234567890123;     /* a bare SI number */
  p.gas.p_supply = 6.3e5 + 101325;          /* "... bar gauge" */
  p.control.x_brake = 0.3629723213038776;   /* not in the file: added, in mm */
  char *buf = NULL;
  size_t len = 0;
  FILE *f = open_memstream(&buf, &len);
  assert_non_null(f);
  int edited = 0;
  pneu_status st = pneu_params_edit_file(path, &p, f, &edited, &err);
  fclose(f);
  if (st != PNEU_OK) print_error("%s\n", err.message);
  assert_int_equal(st, PNEU_OK);
  assert_int_equal(edited, 4);
  const char *want =
      "{\n"
      "  \"_note\": \"my drive, datasheet units\",\n"
      "  \"cylinder\": {\"bore\": \"40 mm\",   \"stroke\": 0.41234567890123},\n"
      "  \"gas\": {\"p_supply\": \"6.3 bar gauge\"},\n"
      "  \"control\": {\n"
      "    \"x_brake\": \"362.97232130387755 mm\",\n"
      "    \"x_slow\": \"313.93587189176213 mm\",\n"
      "    \"x_close\": 0.363\n"
      "  }\n"
      "}\n";
  assert_string_equal(buf, want);
  pneu_params_default(&q);
  st = pneu_params_load_string(&q, buf, len, "edited.json", &err);
  assert_int_equal(st, PNEU_OK);
  assert_params_equal(&p, &q); /* every value bit for bit */
  /* nothing changed: the file byte for byte */
  pneu_params_default(&q);
  assert_int_equal(pneu_params_load_file(&q, path, &err), PNEU_OK);
  free(buf);
  f = open_memstream(&buf, &len);
  assert_int_equal(pneu_params_edit_file(path, &q, f, &edited, &err), PNEU_OK);
  fclose(f);
  assert_int_equal(edited, 0);
  assert_string_equal(buf, text);
  free(buf);
  unlink(path);
}

/* "gauge" is a flag of the parameter table: accepted exactly for the absolute pressures. */
static void test_gauge_flag(void **state) {
  (void)state;
  size_t count, flagged = 0;
  const pneu_param_info *tab = pneu_param_table(&count);
  for (size_t i = 0; i < count; ++i) {
    if (tab[i].kind != PNEU_PARAM_REAL || strcmp(tab[i].unit, "Pa") != 0) {
      assert_int_equal(tab[i].flags & PNEU_PARAM_GAUGE_OK, 0);
      continue;
    }
    int ok = (tab[i].flags & PNEU_PARAM_GAUGE_OK) != 0;
    flagged += (size_t)ok;
    /* flagged ones are described as absolute */
    if (ok) assert_non_null(strstr(tab[i].desc, "absolute"));
    pneu_params p;
    pneu_error err;
    char set[160];
    pneu_params_default(&p);
    snprintf(set, sizeof set, "%s=0.2 bar gauge", tab[i].key);
    pneu_status st = pneu_params_set(&p, set, &err);
    if (ok) {
      assert_int_equal(st, PNEU_OK);
      assert_rel(*(double *)pneu_param_ptr(&p, &tab[i]), 0.2e5 + 101325, 1e-12);
    } else {
      assert_int_equal(st, PNEU_EUNIT);
      assert_non_null(strstr(err.message, "\"gauge\" is not allowed here"));
    }
  }
  assert_int_equal(flagged, 4); /* gas.p_supply, initial.p1, initial.p2, initial.p_sensor */
  EXPECT("{\"brake\": {\"p_engage\": \"0.1 bar gauge\"}}", PNEU_EUNIT, "t.json:1:12: brake.p_engage:",
         "gauge");
}

/* The validator returns the keys of a failed rule in err.key; the loader locates the first one
 * the file gives, without reading the message. */
static void test_error_key(void **state) {
  (void)state;
  pneu_params p;
  pneu_error err;
  pneu_params_default(&p);
  p.carriage.mass = -1;
  assert_int_equal(pneu_params_validate(&p, &err), PNEU_ERANGE);
  assert_string_equal(err.key, "carriage.mass");
  pneu_params_default(&p);
  p.control.x_close = 0.5;
  assert_int_equal(pneu_params_validate(&p, &err), PNEU_ECONSIST);
  assert_string_equal(err.key, "control.x_close,cylinder.stroke");
  pneu_params_default(&p);
  p.sim.max_steps = 2.5;
  assert_int_equal(pneu_params_validate(&p, &err), PNEU_ERANGE);
  assert_string_equal(err.key, "sim.max_steps");
  assert_int_equal(pneu_params_validate(&p, NULL), PNEU_ERANGE);
  pneu_params_default(&p);
  assert_int_equal(pneu_params_validate(&p, &err), PNEU_OK);
  assert_string_equal(err.key, "");
  /* every rule names its keys: the message starts with the first of them */
  static const char *const breaking[][2] = {
      {"cylinder.x01=1e-12", NULL},
      {"cylinder.x02=0.0001", NULL},
      {"carriage.F_static=1", NULL},
      {"control.x_slow=0.39", NULL},
      {"control.x_target=0.399", "cylinder.stroke=0.3"},
      {"gas.p_atm=1.2 bar", "gas.p_supply=1.2 bar"},
      {"sim.dt_out=1", "sim.t_end=0.5"},
      {"brake.p_engage=9 bar", NULL},
      {"control.level=circuit", "control.dp_slow=9 bar"},
      {"brake.type=spring", "brake.x0=0.0001"},
      {"carriage.F_ext=1e5", "initial.p1=1 bar"},
  };
  for (size_t i = 0; i < sizeof breaking / sizeof breaking[0]; ++i) {
    pneu_params_default(&p);
    for (int k = 0; k < 2 && breaking[i][k]; ++k)
      if (pneu_params_set(&p, breaking[i][k], &err) != PNEU_OK) {
        print_error("%s\n", err.message);
        fail();
      }
    pneu_status st = pneu_params_validate(&p, &err);
    size_t first = strcspn(err.key, ",");
    if (st == PNEU_OK || first == 0 || strncmp(err.message, err.key, first) != 0 ||
        err.message[first] != ':') {
      print_error("%s: status %d, key \"%s\", message \"%s\"\n", breaking[i][0], st, err.key,
                  err.message);
      fail();
    }
  }
  /* the second key of a rule locates it when the first is not in the file */
  EXPECT("{\"cylinder\":\n {\"stroke\": 0.3}}", PNEU_ECONSIST, "t.json:2:3: control.x_close: ",
         "must be <= cylinder.stroke");
  /* a key in the message that is not the rule's does not move the location */
  EXPECT("{\"_c\": \"cylinder.stroke\", \"control\": {\"x_target\": 0.45}}", PNEU_ECONSIST,
         "t.json:1:39: control.x_target:");
  /* loader errors carry their key too */
  pneu_params_default(&p);
  assert_int_equal(pneu_params_load_string(&p, "{\"cylinder\": {\"bore\": -1}}", 26, "t", &err),
                   PNEU_ERANGE);
  assert_string_equal(err.key, "cylinder.bore");
  pneu_error_set(&err, PNEU_EIO, "x");
  assert_string_equal(err.key, "");
}

/* Issue 11 item 9: long keys are located at their own position. */
static void test_long_keys(void **state) {
  (void)state;
  for (size_t n = 400; n <= 5000; n += 1150) {
    size_t cap = 2 * n + 200, k;
    char *t = malloc(cap), *key = malloc(n + 1);
    assert_non_null(t);
    assert_non_null(key);
    memset(key, 'k', n);
    key[n] = '\0';
    /* top level, on line 2 */
    k = (size_t)snprintf(t, cap, "{\"cylinder\": {\"bore\": 0.04},\n  \"%s\": 1}", key);
    expect_load(t, k, PNEU_EKEY, "t.json:2:3: kkkkkkkk", "... (a key of", "unknown key",
                (const char *)NULL);
    /* nested, after a short key, on line 3 */
    k = (size_t)snprintf(t, cap, "{\"carriage\": {\"mass\": 6,\n\n   \"%s\": 2}}", key);
    expect_load(t, k, PNEU_EKEY, "t.json:3:4: carriage.kkkk", "unknown key", (const char *)NULL);
    /* a long key of valid form deeper than a section */
    k = (size_t)snprintf(t, cap, "{\"valve\": {\"supply\": {\"%s\": 2}}}", key);
    expect_load(t, k, PNEU_EKEY, "t.json:1:23: valve.supply.kkk", (const char *)NULL);
    /* a long key as a duplicate */
    k = (size_t)snprintf(t, cap, "{\"_%s\": 1,\n \"_%s\": 2}", key, key);
    expect_load(t, k, PNEU_EKEY, "t.json:2:2: duplicate key \"_kkk", "is first given at 1:2",
                (const char *)NULL);
    /* --set */
    k = (size_t)snprintf(t, cap, "%s=1", key);
    expect_set(t, PNEU_EKEY, "--set kkkk");
    free(t);
    free(key);
  }
  /* keys with control characters or non-UTF-8 are echoed escaped */
  EXPECT("{\"cylinder\": {\"bo\\nre\": 1}}", PNEU_EKEY, "t.json:1:15: cylinder.bo\\nre: unknown key");
  EXPECT("{\"cylinder\": {\"b\\u0001\": 1}}", PNEU_EKEY, "t.json:1:15: cylinder.b\\x01: unknown key");
}

/* Issue 11 item 12: the parse cost is bounded before jansson sees the text. */
static void test_parse_bound(void **state) {
  (void)state;
  size_t n = 3u << 20; /* 3 MiB of "[]," in a comment: about a million values */
  char *t = malloc(n + 64);
  assert_non_null(t);
  size_t k = (size_t)sprintf(t, "{\"_c\": [\n");
  while (k + 3 < n) {
    memcpy(t + k, "[],", 3);
    k += 3;
  }
  k += (size_t)sprintf(t + k, "[]]}");
  expect_load(t, k, PNEU_ELIMIT, "t.json:2:", "more than 100000 values", (const char *)NULL);
  /* the same inside a string is text, not values */
  k = (size_t)sprintf(t, "{\"_c\": \"");
  while (k + 3 < n) {
    memcpy(t + k, "[],", 3);
    k += 3;
  }
  k += (size_t)sprintf(t + k, "\"}");
  expect_load(t, k, PNEU_OK, (const char *)NULL);
  /* size */
  memset(t, ' ', n);
  t[0] = '{';
  t[n - 1] = '}';
  char *big = realloc(t, (4u << 20) + 1);
  assert_non_null(big);
  memset(big + n, ' ', (4u << 20) - n);
  big[(4u << 20) - 1] = '}';
  big[n - 1] = ' ';
  expect_load(big, 4u << 20, PNEU_ELIMIT, "t.json: larger than 4 MiB", (const char *)NULL);
  /* depth: 32 levels load (and are reported for what they are), 33 do not */
  char deep[200];
  k = (size_t)sprintf(deep, "{\"_c\": ");
  for (int i = 0; i < 31; ++i) deep[k++] = '[';
  for (int i = 0; i < 31; ++i) deep[k++] = ']';
  k += (size_t)sprintf(deep + k, "}");
  expect_load(deep, k, PNEU_OK, (const char *)NULL);
  k = (size_t)sprintf(deep, "{\"_c\": ");
  for (int i = 0; i < 32; ++i) deep[k++] = '{';
  k += (size_t)sprintf(deep + k, "}");
  expect_load(deep, k, PNEU_ELIMIT, "t.json:1:39: nested deeper than 32 levels",
              (const char *)NULL);
  free(big);
}

/* Echoed text is one printable line: control characters and invalid UTF-8 escaped. */
static void test_escape(void **state) {
  (void)state;
  char out[64];
  assert_string_equal(pneu_text_escape("a\nb\tc\rd", 7, out, sizeof out), "a\\nb\\tc\\rd");
  assert_string_equal(pneu_text_escape("x\001\177y", 4, out, sizeof out), "x\\x01\\x7Fy");
  assert_string_equal(pneu_text_escape("\xff\xfe ok", 5, out, sizeof out), "\\xFF\\xFE ok");
  assert_string_equal(pneu_text_escape("m\xc2\xb2 \xd0\xb2", 6, out, sizeof out), "m\xc2\xb2 \xd0\xb2");
  assert_string_equal(pneu_text_escape("\xc0\xaf", 2, out, sizeof out), "\\xC0\\xAF"); /* overlong */
  assert_string_equal(pneu_text_escape("\xed\xa0\x80", 3, out, sizeof out), "\\xED\\xA0\\x80");
  assert_string_equal(pneu_text_escape("\xe2\x82", 2, out, sizeof out), "\\xE2\\x82"); /* cut */
  assert_string_equal(pneu_text_escape("a\0b", 3, out, sizeof out), "a\\x00b");
  /* never cut inside an escape or a character */
  assert_string_equal(pneu_text_escape("ab\n", 3, out, 4), "ab");
  assert_string_equal(pneu_text_escape("a\xd0\xb2", 3, out, 3), "a");
  assert_int_equal(pneu_text_is_clean("6 bar", 5), 1);
  assert_int_equal(pneu_text_is_clean("a\nb", 3), 0);
  assert_int_equal(pneu_text_is_clean("\xff", 1), 0);
  /* file names in messages */
  pneu_params p;
  pneu_error err;
  pneu_params_default(&p);
  assert_int_equal(pneu_params_load_string(&p, "{\"x\": 1}", 8, "a\nb\xff.json", &err), PNEU_EKEY);
  assert_string_equal(err.message, "a\\nb\\xFF.json:1:2: x: unknown key");
  assert_int_equal(pneu_params_load_file(&p, "/nonexistent/a\nb.json", &err), PNEU_EIO);
  assert_string_equal(err.message, "/nonexistent/a\\nb.json: cannot open: No such file or directory");
  expect_set("cylinder.bore=6 \001m", PNEU_EUNIT, "\\x01m");
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_units),
      cmocka_unit_test(test_defaults_roundtrip),
      cmocka_unit_test(test_changed_roundtrip_file),
      cmocka_unit_test(test_good_file),
      cmocka_unit_test(test_bad_files),
      cmocka_unit_test(test_set),
      cmocka_unit_test(test_write_errors),
      cmocka_unit_test(test_reciprocal_units),
      cmocka_unit_test(test_gauge_flag),
      cmocka_unit_test(test_pressure_reference),
      cmocka_unit_test(test_edit_in_place),
      cmocka_unit_test(test_error_key),
      cmocka_unit_test(test_long_keys),
      cmocka_unit_test(test_parse_bound),
      cmocka_unit_test(test_escape),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
