/*
 * Reservoirs are netlist components (types "reservoir" and "atmosphere", src/circuit/reservoir.c;
 * docs/model.md): any number, at any pressure and temperature, loaded from parameter files as a
 * user writes them (pneu_params_load_string) and run through the public simulator.
 *
 *   - a chamber E (valve.exhaust_volume, 2 cm³) filled from a second supply S3 at 3 bar abs
 *     through an ISO 6358 restriction (C = 1e-8 m³/(s·Pa), b = 0.5) reaches S3's pressure: at
 *     the end of the cycle p_E = 3e5 Pa within 30 Pa (1e-4; the filling's time constant is
 *     ~1 ms in a cycle of ~1 s, so what is left is the solver's tolerance, rtol 1e-6 of the
 *     6 bar scale), and its initial mass flow is the choked ISO 6358 flow
 *     G = C·ρ0·p_S3·sqrt(T0/T_S3), ρ0 = 1.185 kg/m³, T0 = 293.15 K (r = p_a/p_S3 = 0.34 < b;
 *     relative 1e-12), from E at the atmosphere's pressure;
 *   - two reservoirs at 3 bar and different temperatures (293 K, 373 K) feeding twin chambers:
 *     the initial flows are in the ratio sqrt(T_hot/T_cold) (1e-12), and with the energy balance
 *     (adiabatic walls) each chamber's temperature follows the filling's energy balance,
 *     T = p / (p0/T0 + (p - p0)/(k·T_r))  (within 1e-4 relative once filled, at 8 ms, where
 *     the two differ by 14 %; within 1 % at the end of the cycle, see below);
 *   - a reservoir without params follows the drive (--set gas.p_supply moves the supply Pm and
 *     not S3, whose p is its own); a key its params leave out takes the drive's value even when
 *     the file gives the gas section after the netlist; --set netlist.S3.p changes S3 alone;
 *   - the atmosphere's own pressure is the drive's ambient: the chambers start at it;
 *   - the old built-in names: a netlist that joins Pm, Pa undeclared gets the two reservoirs
 *     (the compatibility rule); `pneudrive convert` of old files (a netlist joined to the old
 *     names, and no netlist at all) writes them, and the converted file gives the identical
 *     trace, every number of every row and every event time.
 * Bad netlists (a value out of range, a port, a second atmosphere, a name no component has)
 * are one located line each: tests/cli/bad_inputs.tsv.
 */
#include "pneudrive/pneudrive.h"
#include "test_util.h"

#include <stdlib.h>
#include <string.h>

#include "circuit/circuit.h"
#include "circuit/types.h"

/* The article's program-level netlist (examples/paper.json) joined to the old names Pm, Pa,
 * with extra components appended (a JSON text fragment starting with ",", or ""). */
#define PAPER_NETLIST(extra)                                                                   \
  "{\"name\": \"P1\", \"type\": \"chamber\", \"volume\": \"cylinder.side1\"},\n"               \
  "{\"name\": \"P2\", \"type\": \"chamber\", \"volume\": \"cylinder.side2\"},\n"               \
  "{\"name\": \"P3\", \"type\": \"chamber\", \"volume\": \"sensor.line1\"},\n"                 \
  "{\"name\": \"P4\", \"type\": \"chamber\", \"volume\": \"sensor.line2\"},\n"                 \
  "{\"name\": \"P5\", \"type\": \"chamber\", \"volume\": \"brake.channel\"},\n"                \
  "{\"name\": \"supply\", \"type\": \"restriction\", \"a\": \"Pm\", \"b\": \"P1\", \"open\": "  \
  "\"R2.supply\"},\n"                                                                          \
  "{\"name\": \"feed1\", \"type\": \"restriction\", \"a\": \"P1\", \"b\": \"P3\", \"open\": "   \
  "\"R1.feed\"},\n"                                                                            \
  "{\"name\": \"feed2\", \"type\": \"restriction\", \"a\": \"P1\", \"b\": \"P4\", \"open\": "   \
  "\"R1.feed2\"},\n"                                                                           \
  "{\"name\": \"nozzle1\", \"type\": \"restriction\", \"a\": \"P3\", \"b\": \"Pa\", \"open\": " \
  "\"SA.nozzle1\"},\n"                                                                         \
  "{\"name\": \"nozzle2\", \"type\": \"restriction\", \"a\": \"P4\", \"b\": \"Pa\", \"open\": " \
  "\"SA.nozzle2\"},\n"                                                                         \
  "{\"name\": \"drain_fast\", \"type\": \"restriction\", \"a\": \"P2\", \"b\": \"Pa\", "        \
  "\"open\": \"R2.drain_fast\"},\n"                                                            \
  "{\"name\": \"drain_slow\", \"type\": \"restriction\", \"a\": \"P2\", \"b\": \"Pa\", "        \
  "\"open\": \"R2.drain\"},\n"                                                                 \
  "{\"name\": \"brake_fill\", \"type\": \"restriction\", \"a\": \"Pm\", \"b\": \"P5\", "        \
  "\"open\": \"R3.fill\"},\n"                                                                  \
  "{\"name\": \"brake_vent\", \"type\": \"restriction\", \"a\": \"P5\", \"b\": \"Pa\", "        \
  "\"open\": \"R3.vent\"}" extra

/* The ISO 6358 restriction of the fills: choked below b = 0.5 */
#define FILL_PARAMS "{\"law\": \"iso6358\", \"C\": 1e-8, \"b\": 0.5}"
static const double C_FILL = 1e-8, RHO0 = 1.185, T0_ISO = 293.15;

static void load(pneu_params *p, const char *text) {
  pneu_error err;
  pneu_params_default(p);
  if (pneu_params_load_string(p, text, strlen(text), "in.json", &err)) {
    print_error("%s\n", err.message);
    fail();
  }
}

static void set(pneu_params *p, const char *assignment) {
  pneu_error err;
  if (pneu_params_set(p, assignment, &err)) {
    print_error("%s\n", err.message);
    fail();
  }
}

/* The circuit of p at its initial state y (heap: a circuit is large). */
static pneu_circuit *initial(const pneu_params *p, double *y) {
  pneu_circuit *c = malloc(sizeof *c);
  assert_non_null(c);
  pneu_circuit_init(c, p);
  pneu_circuit_initial(c, y);
  return c;
}

/* The node of a reservoir or chamber (its component's name). */
static int node(const pneu_circuit *c, const char *name) {
  const int i = pneu_net_find_node(&c->net, name);
  assert_int_not_equal(i, -1);
  return i;
}

/* The initial mass flow of edge name [kg/s]. */
static double initial_flow(const pneu_circuit *c, const double *y, const char *name) {
  const int k = pneu_net_find_edge(&c->net, name);
  if (k < 0) {
    print_error("no edge %s\n", name);
    fail();
  }
  pneu_eval e;
  pneu_circuit_eval(c, y, &e);
  return e.G[k];
}

/* The last value of trace column name. */
static double last(const pneu_trace *tr, const char *name) {
  const int col = pneu_trace_column_find(tr, name);
  if (col < 0) {
    print_error("no column %s\n", name);
    fail();
  }
  return tr->data[(tr->rows - 1) * (size_t)pneu_trace_ncols(tr) + (size_t)col];
}

/* ---- a second supply ------------------------------------------------------------------------ */

static const char *const second_supply =
    "{\"netlist\": [\n" PAPER_NETLIST(
        ",\n{\"name\": \"S3\", \"type\": \"reservoir\", \"params\": {\"p\": \"3 bar\"}},\n"
        "{\"name\": \"E\", \"type\": \"chamber\", \"volume\": \"valve.exhaust_volume\"},\n"
        "{\"name\": \"fill\", \"type\": \"restriction\", \"a\": \"S3\", \"b\": \"E\", "
        "\"params\": " FILL_PARAMS "}") "]}";

static void fill_from_second_supply(void **state) {
  (void)state;
  pneu_params p;
  load(&p, second_supply);
  double y[PNEU_MAX_STATES];
  pneu_circuit *c = initial(&p, y);
  const int s3 = node(c, "S3"), e = node(c, "E");
  assert_int_equal(c->net.node[s3].kind, PNEU_NODE_RESERVOIR);
  assert_close(c->net.node[s3].p, 3e5, 0.0);
  assert_close(c->net.node[s3].T, p.gas.T_supply, 0.0);
  assert_close(y[c->net.node[e].ch.ip], p.gas.p_atm, 0.0); /* E starts at the atmosphere */
  /* choked (p_a/p_S3 = 0.34 < b): G = C ρ0 p_u sqrt(T0/T_u) */
  const double G0 = C_FILL * RHO0 * 3e5 * sqrt(T0_ISO / p.gas.T_supply);
  assert_rel(initial_flow(c, y, "fill"), G0, 1e-12);
  free(c);

  pneu_trace tr;
  pneu_result r;
  run_cycle(&p, &tr, &r);
  assert_close(last(&tr, "pE_Pa"), 3e5, 30.0); /* steady state: E at S3's pressure */
  /* the drive itself is the article's: the same stop as without S3 and E */
  pneu_params q;
  load_example(&q, "paper.json");
  pneu_trace tq;
  pneu_result rq;
  run_cycle(&q, &tq, &rq);
  assert_close(last(&tr, "x_m"), last(&tq, "x_m"), 1e-6);
  pneu_trace_free(&tq);
  pneu_trace_free(&tr);
}

/* ---- two temperatures ------------------------------------------------------------------------ */

static const char *const two_temperatures =
    "{\"gas\": {\"thermal\": \"energy\"}, \"netlist\": [\n" PAPER_NETLIST(
        ",\n{\"name\": \"Scold\", \"type\": \"reservoir\", \"params\": {\"p\": \"3 bar\", \"T\": "
        "\"293 K\"}},\n"
        "{\"name\": \"Shot\", \"type\": \"reservoir\", \"params\": {\"p\": \"3 bar\", \"T\": "
        "\"373 K\"}},\n"
        "{\"name\": \"Ec\", \"type\": \"chamber\", \"volume\": \"valve.exhaust_volume\"},\n"
        "{\"name\": \"Eh\", \"type\": \"chamber\", \"volume\": \"valve.exhaust_volume\"},\n"
        "{\"name\": \"fill_c\", \"type\": \"restriction\", \"a\": \"Scold\", \"b\": \"Ec\", "
        "\"params\": " FILL_PARAMS "},\n"
        "{\"name\": \"fill_h\", \"type\": \"restriction\", \"a\": \"Shot\", \"b\": \"Eh\", "
        "\"params\": " FILL_PARAMS "}") "]}";

/* The temperature of a rigid adiabatic chamber filled from p0, T0 to p from gas at T_r (mass
 * and energy balance: U = p W/(k-1), dU = c_p T_r dm). */
static double filled_temperature(double p, double p0, double T0, double T_r, double k) {
  return p / (p0 / T0 + (p - p0) / (k * T_r));
}

static void two_temperatures_case(void **state) {
  (void)state;
  pneu_params p;
  load(&p, two_temperatures);
  double y[PNEU_MAX_STATES];
  pneu_circuit *c = initial(&p, y);
  assert_close(c->net.node[node(c, "Shot")].T, 373.0, 0.0);
  assert_close(c->net.node[node(c, "Scold")].T, 293.0, 0.0);
  const double Gc = initial_flow(c, y, "fill_c"), Gh = initial_flow(c, y, "fill_h");
  assert_rel(Gc / Gh, sqrt(373.0 / 293.0), 1e-12);
  assert_rel(Gc, C_FILL * RHO0 * 3e5 * sqrt(T0_ISO / 293.0), 1e-12);
  free(c);

  pneu_trace tr;
  pneu_result r;
  run_cycle(&p, &tr, &r);
  const double p0 = p.gas.p_atm, T0 = p.gas.T_supply, k = p.gas.k;
  /* filled (8 ms, some 400 time constants): the closed form */
  const double t = 0.008;
  const double pc = pneu_trace_value_at(&tr, pneu_trace_column_find(&tr, "pEc_Pa"), t);
  const double ph = pneu_trace_value_at(&tr, pneu_trace_column_find(&tr, "pEh_Pa"), t);
  const double Tc = pneu_trace_value_at(&tr, pneu_trace_column_find(&tr, "TEc_K"), t);
  const double Th = pneu_trace_value_at(&tr, pneu_trace_column_find(&tr, "TEh_K"), t);
  print_message("at %g s: cold p %.8g Pa T %.8g K (closed form %.8g); hot p %.8g Pa T %.8g K "
                "(%.8g)\n", t, pc, Tc, filled_temperature(pc, p0, T0, 293.0, k), ph, Th,
                filled_temperature(ph, p0, T0, 373.0, k));
  assert_close(pc, 3e5, 1.0);
  assert_close(ph, 3e5, 1.0);
  assert_rel(Tc, filled_temperature(pc, p0, T0, 293.0, k), 1e-4);
  assert_rel(Th, filled_temperature(ph, p0, T0, 373.0, k), 1e-4);
  /* at the end of the cycle: still at the reservoirs' pressure; the temperatures drift from
   * the closed form at the drive's events (a solver restart dips the stiff 2 cm³ chamber's
   * pressure by < 1 Pa, and the refill is at T_r: 0.3 % for the cold one), held to 1 % */
  print_message("at the end: cold T %.8g K, hot T %.8g K\n", last(&tr, "TEc_K"), last(&tr, "TEh_K"));
  assert_close(last(&tr, "pEc_Pa"), 3e5, 30.0);
  assert_close(last(&tr, "pEh_Pa"), 3e5, 30.0);
  assert_rel(last(&tr, "TEc_K"), filled_temperature(3e5, p0, T0, 293.0, k), 1e-2);
  assert_rel(last(&tr, "TEh_K"), filled_temperature(3e5, p0, T0, 373.0, k), 1e-2);
  assert_lt(1.1 * Tc, Th); /* the two differ by far more than the tolerance */
  pneu_trace_free(&tr);
}

/* ---- defaults that follow the drive ---------------------------------------------------------- */

static void values_follow_the_drive(void **state) {
  (void)state;
  pneu_params p;
  load(&p, second_supply);
  set(&p, "gas.p_supply=7 bar");
  double y[PNEU_MAX_STATES];
  pneu_circuit *c = initial(&p, y);
  assert_close(c->net.node[node(c, "Pm")].p, 7e5, 0.0); /* the compatibility rule's Pm */
  assert_close(c->net.node[node(c, "S3")].p, 3e5, 0.0); /* its own */
  assert_close(c->net.node[node(c, "Pa")].p, p.gas.p_atm, 0.0);
  free(c);
  set(&p, "netlist.S3.p=4 bar");
  set(&p, "netlist.Pa.p=0.95 bar"); /* the atmosphere's own pressure: the drive's ambient */
  c = initial(&p, y);
  assert_close(c->net.node[node(c, "S3")].p, 4e5, 0.0);
  assert_close(c->net.node[node(c, "Pm")].p, 7e5, 0.0);
  assert_close(c->p_amb, 0.95e5, 1e-9);
  assert_close(y[c->net.node[node(c, "E")].ch.ip], 0.95e5, 1e-9); /* chambers start at it */
  free(c);
  /* a key its params leave out: the drive's value, the gas section after the netlist */
  char text[8192];
  snprintf(text, sizeof text, "%.*s, \"gas\": {\"T_supply\": \"300 K\"}}",
           (int)strlen(second_supply) - 1, second_supply);
  load(&p, text);
  c = initial(&p, y);
  assert_close(c->net.node[node(c, "S3")].T, 300.0, 0.0);
  assert_close(c->net.node[node(c, "S3")].p, 3e5, 0.0);
  free(c);
}

/* ---- the old names and convert ---------------------------------------------------------------- */

static void traces_equal(const pneu_trace *a, const pneu_trace *b) {
  assert_int_equal(a->rows, b->rows);
  assert_int_equal(pneu_trace_ncols(a), pneu_trace_ncols(b));
  assert_int_equal(a->nevents, b->nevents);
  const size_t n = a->rows * (size_t)pneu_trace_ncols(a);
  for (size_t i = 0; i < n; ++i)
    if (!(a->data[i] == b->data[i])) {
      print_error("value %zu (row %zu) differs: %.17g vs %.17g\n", i,
                  i / (size_t)pneu_trace_ncols(a), a->data[i], b->data[i]);
      fail();
    }
  for (size_t i = 0; i < a->nevents; ++i) assert_true(a->events[i].t == b->events[i].t);
}

/* The file at path converted into tmp; its text in buf. */
static void convert_file(const char *path, const char *tmp, char *buf, size_t n) {
  FILE *f = fopen(tmp, "w+");
  assert_non_null(f);
  pneu_error err;
  int converted = -1;
  if (pneu_params_convert(path, f, &converted, &err)) {
    print_error("%s\n", err.message);
    fail();
  }
  assert_int_not_equal(converted, 0); /* reservoirs declared, or the reference netlist added */
  assert_int_equal(fflush(f), 0);
  rewind(f);
  const size_t len = fread(buf, 1, n - 1, f);
  buf[len] = '\0';
  assert_int_equal(fclose(f), 0);
}

static void load_path(pneu_params *p, const char *path) {
  pneu_error err;
  pneu_params_default(p);
  if (pneu_params_load_file(p, path, &err)) {
    print_error("%s\n", err.message);
    fail();
  }
}

static void convert_round_trip(void **state) {
  (void)state;
  const char *const old_form = "test_reservoirs_old.json"; /* no netlist section at all */
  FILE *f = fopen(old_form, "w");
  assert_non_null(f);
  assert_true(fputs("{\"control\": {\"level\": \"circuit\"}, \"cylinder\": {\"bore\": \"40 mm\"}}\n",
                    f) >= 0);
  assert_int_equal(fclose(f), 0);
  static const char *const old[] = {"examples/paper_mufflers.json", "examples/paper_circuit.json",
                                    "examples/afe.json", NULL};
  static char text[1 << 16];
  for (size_t i = 0; i < sizeof old / sizeof old[0]; ++i) {
    char path[512];
    if (old[i])
      snprintf(path, sizeof path, "%s/%s", PNEU_SOURCE_DIR, old[i]);
    else
      snprintf(path, sizeof path, "%s", old_form);
    const char *tmp = "test_reservoirs_converted.json";
    convert_file(path, tmp, text, sizeof text);
    assert_non_null(strstr(text, "{\"name\": \"Pm\", \"type\": \"reservoir\"}"));
    assert_non_null(strstr(text, "{\"name\": \"Pa\", \"type\": \"atmosphere\"}"));
    pneu_params a, b;
    load_path(&a, path);
    load_path(&b, tmp);
    pneu_trace ta, tb;
    pneu_result ra, rb;
    run_cycle(&a, &ta, &ra);
    run_cycle(&b, &tb, &rb);
    print_message("%s: %zu rows, %zu events, identical after convert\n", path, ta.rows,
                  ta.nevents);
    traces_equal(&ta, &tb);
    pneu_trace_free(&ta);
    pneu_trace_free(&tb);
    assert_int_equal(remove(tmp), 0);
  }
  assert_int_equal(remove(old_form), 0);
}

/* A netlist built in C joined to the old names gets the same reservoirs (pneu_circuit_init,
 * pneu_params_validate): the reference cycle. */
static void compat_in_c(void **state) {
  (void)state;
  pneu_params p, q;
  load_example(&p, "paper.json");
  q = p;
  /* p: its netlist as the file gives it, joined to the old names; q: the reference netlist */
  pneu_netlist_reference(q.control.level, &q.netlist);
  assert_int_equal(pneu_net_def_find(&q.netlist, "Pm"), 0);
  assert_int_equal(pneu_net_def_find(&q.netlist, "Pa"), 1);
  p.netlist.n = 0;
  for (int i = 2; i < q.netlist.n; ++i) p.netlist.c[p.netlist.n++] = q.netlist.c[i];
  pneu_error err;
  if (pneu_params_validate(&p, &err)) {
    print_error("%s\n", err.message);
    fail();
  }
  pneu_trace ta, tb;
  pneu_result ra, rb;
  run_cycle(&p, &ta, &ra);
  run_cycle(&q, &tb, &rb);
  traces_equal(&ta, &tb);
  pneu_trace_free(&ta);
  pneu_trace_free(&tb);
}

/* The compatibility rule adds the reservoirs of the article's program-level netlist (data,
 * pneu_netlist_article; reservoir.c): every variant (program, circuit, the proportional Р2)
 * declares the same reservoirs, same names, types and order, so the rule is the same whatever a
 * file's level and strategy. */
static void article_reservoirs_alike(void **state) {
  (void)state;
  const pneu_netlist_def *v[3] = {pneu_netlist_article(PNEU_LEVEL_PROGRAM, 0),
                                  pneu_netlist_article(PNEU_LEVEL_CIRCUIT, 0),
                                  pneu_netlist_article(PNEU_LEVEL_PROGRAM, 1)};
  char names[3][256];
  for (int k = 0; k < 3; ++k) {
    assert_non_null(v[k]);
    size_t len = 0;
    names[k][0] = '\0';
    for (int i = 0; i < v[k]->n; ++i)
      if (pneu_comp_kind_of(v[k]->c[i].type) == PNEU_COMP_RESERVOIR)
        len += (size_t)snprintf(names[k] + len, sizeof names[k] - len, "%s:%s ",
                                v[k]->c[i].name, v[k]->c[i].type);
    assert_true(len > 0);
  }
  assert_string_equal(names[0], names[1]);
  assert_string_equal(names[0], names[2]);
  assert_string_equal(pneu_netlist_article_error(PNEU_LEVEL_CIRCUIT, 0), "");
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(article_reservoirs_alike),
      cmocka_unit_test(fill_from_second_supply),
      cmocka_unit_test(two_temperatures_case),
      cmocka_unit_test(values_follow_the_drive),
      cmocka_unit_test(convert_round_trip),
      cmocka_unit_test(compat_in_c),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
