/*
 * The pneumatic line (netlist type "line", src/circuit/line.c; docs/lines.md) against closed
 * forms, and the energy model's wall heat transfer (src/gas/wall.c) in its two limits.
 *
 * The line's own tests integrate pneu_circuit_rhs with a classical fixed-step RK4 written here
 * (independent of the solver layer), the carriage held, so every fact is the line's:
 *   - friction factor: 64/Re in laminar flow (relative 1e-3 up to Re = 1500), Colebrook-White
 *     in turbulent flow (2.5 % for 1e4 <= Re <= 1e7, 1.3 % from 3e4, ε/d up to 1e-2; the
 *     correlation is Churchill's, src/gas/pipe.c), continuous through the transition;
 *   - a 1 % pressure step at the open end of a 10 m line closed at the other end arrives after
 *     L/c, c = sqrt(k·R·T) (within 2 %);
 *   - the same line rings at its quarter-wave frequency c/(4L) (within 3 %);
 *   - two lines of one netlist that carry their own parameters (inline "params", 10 m and
 *     4 m) each pass the step after their own L/c (4 %; their difference 6 m / c within 2 %);
 *   - a steady laminar flow (10 Pa over 2 m of 4 mm line) is Hagen-Poiseuille's,
 *     G = ρ·π·d⁴·Δp/(128·μ·L) (within 1 %), the same through every face (1e-6);
 *   - a steady turbulent flow (1 kPa over 1 m of 10 mm line, Re ≈ 2·10⁴) is
 *     Δp = f·(L/d)·ρ·w²/2 with Colebrook's f (within 2 %);
 *   - the analytic Jacobian of a line's faces and cells matches central differences;
 *   - a line of zero length vanishes: the reference cycle with two such lines in its netlist
 *     is the reference cycle, every column of every row equal;
 *   - with cylinder.ports = one_end a line to chamber 2 holds the volume A·(L_line + stroke).
 * The 3 m drive (examples/long_stroke.json): both solvers stop it within ±0.5 mm after five
 * stages and agree within 1 ms and 0.1 mm; its cycle time converges with the drain line's
 * segments (within 1 ms of 32 segments from 12 on); a longer drain line raises the error.
 * Heat transfer:
 *   - a sealed rigid chamber at T0 relaxes to the wall as T_w + (T0 - T_w)·exp(-t/τ),
 *     τ = m·c_v/(h·A) (RK4 on pneu_chamber_energy_wall, 1e-4 relative at t = τ);
 *   - h = 0 is the energy model's cycle exactly; h → ∞ approaches the isothermal model (the
 *     stop time and position within 1 ms and 0.1 mm at h = 10⁵ W/(m²·K), closer than at 10³).
 */
#include "pneudrive/pneudrive.h"
#include "test_util.h"

#include <stdlib.h>
#include <string.h>

#include "circuit/circuit.h"
#include "circuit/jacobian.h"
#include "pneudrive/report.h"

/* ---- netlists ------------------------------------------------------------------------------- */

static void comp(pneu_netlist_def *d, const char *name, const char *type, const char *a,
                 const char *b, const char *vol_or_open, const char *params) {
  pneu_component_def *c = &d->c[d->n++];
  memset(c, 0, sizeof *c);
  snprintf(c->name, sizeof c->name, "%s", name);
  snprintf(c->type, sizeof c->type, "%s", type);
  snprintf(c->a, sizeof c->a, "%s", a ? a : "");
  snprintf(c->b, sizeof c->b, "%s", b ? b : "");
  if (strcmp(type, "chamber") == 0)
    snprintf(c->volume, sizeof c->volume, "%s", vol_or_open);
  else if (vol_or_open)
    snprintf(c->open, sizeof c->open, "%s", vol_or_open);
  snprintf(c->params, sizeof c->params, "%s", params ? params : "");
}

/* The chambers every netlist needs (the carriage's sides, the brake channel, the sensor's) and a line
 * `line.line3` from node a to node b; chamber E (volume valve.exhaust_volume) if asked. */
static void line_test_params(pneu_params *p, const char *a, const char *b, double L, double d,
                             int n) {
  pneu_params_default(p);
  pneu_netlist_def *nl = &p->netlist;
  nl->n = 0;
  comp(nl, "P1", "chamber", NULL, NULL, "cylinder.side1", NULL);
  comp(nl, "P2", "chamber", NULL, NULL, "cylinder.side2", NULL);
  comp(nl, "P5", "chamber", NULL, NULL, "brake.channel", NULL);
  /* the jet sensor's chambers: the program level's PLC inputs read them (not joined here) */
  comp(nl, "P3", "chamber", NULL, NULL, "sensor.line1", NULL);
  comp(nl, "P4", "chamber", NULL, NULL, "sensor.line2", NULL);
  if (strcmp(b, "E") == 0) comp(nl, "E", "chamber", NULL, NULL, "valve.exhaust_volume", NULL);
  comp(nl, "L", "line", a, b, NULL, "line.line3");
  p->line.line3.length = L;
  p->line.line3.d = d;
  p->line.line3.segments = n;
  p->carriage.F_static = p->carriage.F_coulomb = 1e5; /* the carriage stays where it is */
}

static void init_checked(pneu_circuit *c, const pneu_params *p) {
  pneu_error err;
  if (pneu_params_validate(p, &err)) {
    print_error("%s\n", err.message);
    fail();
  }
  pneu_circuit_init(c, p);
}

/* A circuit of p (validated; free it) and its initial state in y. */
static pneu_circuit *new_circuit(const pneu_params *p, double *y) {
  pneu_circuit *c = malloc(sizeof *c);
  assert_non_null(c);
  init_checked(c, p);
  pneu_circuit_initial(c, y);
  return c;
}

/* Classical RK4 of pneu_circuit_rhs over [0, t] in steps of h; calls probe after each step. */
typedef void (*probe_fn)(const pneu_circuit *c, double t, const double *y, void *ctx);
static void rk4(const pneu_circuit *c, double *y, double t_end, double h, probe_fn probe,
                void *ctx) {
  const int n = c->L.n;
  double k1[PNEU_MAX_STATES], k2[PNEU_MAX_STATES], k3[PNEU_MAX_STATES], k4[PNEU_MAX_STATES],
      yt[PNEU_MAX_STATES];
  const long steps = lround(t_end / h);
  for (long s = 0; s < steps; ++s) {
    const double t = s * h;
    pneu_circuit_rhs(c, t, y, k1);
    for (int i = 0; i < n; ++i) yt[i] = y[i] + 0.5 * h * k1[i];
    pneu_circuit_rhs(c, t + 0.5 * h, yt, k2);
    for (int i = 0; i < n; ++i) yt[i] = y[i] + 0.5 * h * k2[i];
    pneu_circuit_rhs(c, t + 0.5 * h, yt, k3);
    for (int i = 0; i < n; ++i) yt[i] = y[i] + h * k3[i];
    pneu_circuit_rhs(c, t + h, yt, k4);
    for (int i = 0; i < n; ++i) y[i] += h / 6.0 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
    if (probe) probe(c, t + h, y, ctx);
  }
}

static int node(const pneu_circuit *c, const char *name) {
  const int i = pneu_net_find_node(&c->net, name);
  if (i < 0) {
    print_error("no node %s\n", name);
    fail();
  }
  return i;
}

/* every cell of line L (and chamber E) at pressure p0, every face at rest */
static void line_at(const pneu_circuit *c, double *y, double p0) {
  for (int i = 0; i < c->net.nnodes; ++i) {
    const pneu_node *nd = &c->net.node[i];
    if (nd->kind == PNEU_NODE_CHAMBER && (strncmp(nd->name, "L.", 2) == 0 ||
                                          strcmp(nd->name, "E") == 0))
      y[nd->ch.ip] = p0;
  }
}

/* ---- friction factor ----------------------------------------------------------------------- */

static double colebrook(double Re, double rr) {
  double f = 0.02;
  for (int i = 0; i < 200; ++i) {
    const double x = -2.0 * log10(rr / 3.7 + 2.51 / (Re * sqrt(f)));
    f = 1.0 / (x * x);
  }
  return f;
}

static void friction_factor(void **state) {
  (void)state;
  for (double Re = 1.0; Re <= 1500.0; Re *= 1.3)
    assert_rel(pneu_pipe_friction(Re, 1e-3), 64.0 / Re, 1e-3);
  assert_close(pneu_pipe_friction_ratio(0.0, 0.0), 1.0, 0.0); /* finite at rest */
  const double rrs[] = {0.0, 1e-5, 1e-4, 1e-3, 1e-2};
  const double Res[] = {1e4, 3e4, 1e5, 1e6, 1e7};
  for (size_t j = 0; j < sizeof rrs / sizeof rrs[0]; ++j)
    for (size_t i = 0; i < sizeof Res / sizeof Res[0]; ++i)
      assert_rel(pneu_pipe_friction(Res[i], rrs[j]), colebrook(Res[i], rrs[j]),
                 Res[i] >= 3e4 ? 0.013 : 0.025);
  /* continuous through the transition: no step of more than 0.5 % per 0.1 % of Re */
  double prev = pneu_pipe_friction(1500.0, 0.0);
  for (double Re = 1500.0 * 1.001; Re < 6000.0; Re *= 1.001) {
    const double f = pneu_pipe_friction(Re, 0.0);
    assert_rel(f, prev, 0.005);
    prev = f;
  }
}

/* ---- waves ---------------------------------------------------------------------------------- */

typedef struct wave_probe {
  int iE;          /* state of chamber E's pressure */
  double p0, dp;   /* initial pressure, step */
  double t_arrive; /* first time p_E - p0 >= dp (half the reflected 2·dp) */
  double t_up[64]; /* upward crossings of p_E through the supply pressure */
  int nup;
  double last;
} wave_probe;

static void wave_record(const pneu_circuit *c, double t, const double *y, void *ctx) {
  wave_probe *w = ctx;
  const double pE = y[w->iE], pm = c->p.gas.p_supply;
  if (w->t_arrive < 0 && pE - w->p0 >= w->dp) w->t_arrive = t;
  if (w->last < pm && pE >= pm && w->nup < 64) w->t_up[w->nup++] = t;
  w->last = pE;
}

/* 10 m of 20 mm line, 32 segments, open to the supply at a, closed at b by chamber E of 1 cm³
 * (0.03 % of the line's volume); the line starts 1 % below the supply pressure. */
static void wave_run(double t_end, wave_probe *w, double *c_wave) {
  pneu_params p;
  line_test_params(&p, "Pm", "E", 10.0, 0.02, PNEU_LINE_MAX_SEGMENTS);
  p.valve.exhaust_volume = 1e-6;
  double y[PNEU_MAX_STATES];
  pneu_circuit *c = new_circuit(&p, y);
  const double pm = p.gas.p_supply, p0 = 0.99 * pm;
  line_at(c, y, p0);
  *w = (wave_probe){.iE = c->net.node[node(c, "E")].ch.ip, .p0 = p0, .dp = pm - p0,
                    .t_arrive = -1, .last = p0};
  *c_wave = sqrt(p.gas.k * p.gas.R * pneu_gas_temperature(&p.gas, p0));
  rk4(c, y, t_end, 2e-5, wave_record, w);
  free(c);
}

static void step_arrives_after_L_over_c(void **state) {
  (void)state;
  wave_probe w;
  double cw;
  wave_run(0.05, &w, &cw);
  const double expect = 10.0 / cw;
  print_message("step arrival %.3f ms, L/c = %.3f ms (c = %.1f m/s)\n", 1e3 * w.t_arrive,
                1e3 * expect, cw);
  assert_true(w.t_arrive > 0);
  assert_rel(w.t_arrive, expect, 0.02);
}

static void quarter_wave_resonance(void **state) {
  (void)state;
  wave_probe w;
  double cw;
  wave_run(0.75, &w, &cw); /* about six periods */
  assert_true(w.nup >= 4);
  /* the mean period over the upward crossings after the first */
  const double T = (w.t_up[w.nup - 1] - w.t_up[1]) / (w.nup - 2);
  const double f_expect = cw / (4.0 * 10.0);
  print_message("ringing at %.3f Hz over %d periods, c/(4L) = %.3f Hz\n", 1.0 / T, w.nup - 2,
                f_expect);
  assert_rel(1.0 / T, f_expect, 0.03);
}

/* Two lines that carry their own parameters (an inline "params" each, docs/lines.md), loaded
 * from a file's text as a user writes it: 10 m and 4 m of 20 mm line in 32 and 16 segments, both
 * open to the supply and closed by chambers E1, E2 of 1 cm³. A 1 % step from the supply
 * arrives at each closed end after its own L/c: within 4 % (coarser cells than the single
 * 48-segment line above, whose 2 % the front's lag of a few cells takes up), and the
 * difference of the two arrivals, in which that lag at the ends cancels, is (10 - 4) m / c
 * within 2 %. */
static const char two_lines_json[] =
    "{\"valve\": {\"exhaust_volume\": \"1 cm^3\"},\n"
    " \"carriage\": {\"F_static\": \"1e5 N\", \"F_coulomb\": \"1e5 N\"},\n"
    " \"netlist\": [\n"
    "  {\"name\": \"P1\", \"type\": \"chamber\", \"volume\": \"cylinder.side1\"},\n"
    "  {\"name\": \"P2\", \"type\": \"chamber\", \"volume\": \"cylinder.side2\"},\n"
    "  {\"name\": \"P5\", \"type\": \"chamber\", \"volume\": \"brake.channel\"},\n"
    "  {\"name\": \"P3\", \"type\": \"chamber\", \"volume\": \"sensor.line1\"},\n"
    "  {\"name\": \"P4\", \"type\": \"chamber\", \"volume\": \"sensor.line2\"},\n"
    "  {\"name\": \"E1\", \"type\": \"chamber\", \"volume\": \"valve.exhaust_volume\"},\n"
    "  {\"name\": \"E2\", \"type\": \"chamber\", \"volume\": \"valve.exhaust_volume\"},\n"
    "  {\"name\": \"L1\", \"type\": \"line\", \"a\": \"Pm\", \"b\": \"E1\",\n"
    "   \"params\": {\"length\": \"10 m\", \"d\": \"20 mm\", \"segments\": 32}},\n"
    "  {\"name\": \"L2\", \"type\": \"line\", \"a\": \"Pm\", \"b\": \"E2\",\n"
    "   \"params\": {\"length\": \"400 cm\", \"d\": \"20 mm\", \"segments\": 16}}]}\n";

typedef struct two_probe {
  int iE[2];
  double p0, dp, t_arrive[2];
} two_probe;

static void two_record(const pneu_circuit *c, double t, const double *y, void *ctx) {
  (void)c;
  two_probe *w = ctx;
  for (int k = 0; k < 2; ++k)
    if (w->t_arrive[k] < 0 && y[w->iE[k]] - w->p0 >= w->dp) w->t_arrive[k] = t;
}

static void two_lines_own_lengths(void **state) {
  (void)state;
  pneu_params p;
  pneu_error err;
  pneu_params_default(&p);
  if (pneu_params_load_string(&p, two_lines_json, strlen(two_lines_json), "two_lines.json",
                              &err)) {
    print_error("%s\n", err.message);
    fail();
  }
  /* each line holds its own values; the groups line.* are untouched defaults */
  const int l1 = pneu_net_def_find(&p.netlist, "L1"), l2 = pneu_net_def_find(&p.netlist, "L2");
  assert_true(l1 >= 0 && l2 >= 0 && p.netlist.c[l1].own && p.netlist.c[l2].own);
  assert_rel(p.netlist.c[l1].own_params.line.length, 10.0, 1e-15);
  assert_rel(p.netlist.c[l2].own_params.line.length, 4.0, 1e-15);
  assert_close(p.line.line3.length, 0.0, 0.0);
  double y[PNEU_MAX_STATES];
  pneu_circuit *c = new_circuit(&p, y);
  const double pm = p.gas.p_supply, p0 = 0.99 * pm;
  int cells = 0;
  for (int i = 0; i < c->net.nnodes; ++i) {
    const pneu_node *nd = &c->net.node[i];
    if (nd->kind != PNEU_NODE_CHAMBER) continue;
    if (nd->name[0] == 'L' || nd->name[0] == 'E') y[nd->ch.ip] = p0;
    cells += nd->name[0] == 'L';
  }
  assert_int_equal(cells, 32 + 16);
  two_probe w = {.iE = {c->net.node[node(c, "E1")].ch.ip, c->net.node[node(c, "E2")].ch.ip},
                 .p0 = p0, .dp = pm - p0, .t_arrive = {-1, -1}};
  const double cw = sqrt(p.gas.k * p.gas.R * pneu_gas_temperature(&p.gas, p0));
  rk4(c, y, 0.05, 2e-5, two_record, &w);
  free(c);
  print_message("own lines: arrival %.3f ms (10 m, L/c %.3f ms), %.3f ms (4 m, L/c %.3f ms)\n",
                1e3 * w.t_arrive[0], 1e4 / cw, 1e3 * w.t_arrive[1], 4e3 / cw);
  assert_true(w.t_arrive[0] > 0 && w.t_arrive[1] > 0);
  assert_rel(w.t_arrive[0], 10.0 / cw, 0.04);
  assert_rel(w.t_arrive[1], 4.0 / cw, 0.04);
  assert_rel(w.t_arrive[0] - w.t_arrive[1], 6.0 / cw, 0.02);
}

/* ---- steady flows -------------------------------------------------------------------------- */

/* A line from the supply to the atmosphere, both set close together; returns the flow of
 * every face after t_end (faces[]), and the mean density. */
static int steady_run(double p_hi, double p_lo, double L, double d, double eps, double t_end,
                      double h, double *q, double *rho) {
  pneu_params p;
  line_test_params(&p, "Pm", "Pa", L, d, 8);
  p.gas.p_supply = p_hi;
  p.gas.p_atm = p_lo;
  p.initial.p1 = p.initial.p2 = p.initial.p_sensor = p_lo;
  p.brake.p_engage = 1.0; /* below the 10 Pa between the two reservoirs */
  p.line.line3.roughness = eps;
  pneu_circuit *c = malloc(sizeof *c);
  assert_non_null(c);
  init_checked(c, &p);
  double y[PNEU_MAX_STATES];
  pneu_circuit_initial(c, y);
  line_at(c, y, 0.5 * (p_hi + p_lo));
  rk4(c, y, t_end, h, NULL, NULL);
  int nf = 0;
  for (int k = 0; k < c->net.nedges; ++k)
    if (c->net.edge[k].ops->flow_is_state) q[nf++] = y[c->net.edge[k].face.iq];
  *rho = 0.5 * (p_hi + p_lo) / (p.gas.R * p.gas.T_supply);
  free(c);
  return nf;
}

static void poiseuille(void **state) {
  (void)state;
  const double p_hi = 1.2e5, dp = 10.0, L = 2.0, d = 0.004, mu = 1.81e-5;
  double q[PNEU_LINE_MAX_SEGMENTS + 1], rho;
  const int nf = steady_run(p_hi, p_hi - dp, L, d, 1.5e-6, 1.2, 2e-4, q, &rho);
  assert_int_equal(nf, 9); /* both ends joined to nodes: N + 1 faces */
  const double G = rho * PNEU_PI * pow(d, 4) * dp / (128.0 * mu * L);
  const double Re = G * d / (pneu_area_of_diameter(d) * mu);
  print_message("Poiseuille: G = %.6g kg/s, line %.6g kg/s (Re = %.1f)\n", G, q[4], Re);
  assert_true(Re < 100);
  for (int j = 0; j < nf; ++j) assert_rel(q[j], q[4], 1e-6); /* steady: one flow */
  assert_rel(q[4], G, 0.01);
}

static void turbulent_friction(void **state) {
  (void)state;
  const double p_hi = 1.2e5, dp = 1000.0, L = 1.0, d = 0.01, mu = 1.81e-5;
  const double eps[] = {0.0, 5e-5}; /* smooth; ε/d = 0.5 %, a corroded or rough tube */
  for (int e = 0; e < 2; ++e) {
    double q[PNEU_LINE_MAX_SEGMENTS + 1], rho;
    const int nf = steady_run(p_hi, p_hi - dp, L, d, eps[e], 0.6, 5e-5, q, &rho);
    assert_int_equal(nf, 9);
    /* Δp = f(Re)·(L/d)·ρ·w²/2 with Colebrook's f, solved for w by fixed point */
    double w = 10.0;
    for (int i = 0; i < 200; ++i) {
      const double Re = rho * w * d / mu;
      w = sqrt(2.0 * dp * d / (colebrook(Re, eps[e] / d) * L * rho));
    }
    const double G = rho * w * pneu_area_of_diameter(d);
    print_message("turbulent (ε = %g m): Colebrook G = %.6g kg/s (Re = %.0f), line %.6g kg/s\n",
                  eps[e], G, rho * w * d / mu, q[4]);
    assert_true(rho * w * d / mu > 1e4);
    assert_rel(q[0], q[nf - 1], 1e-4);
    assert_rel(q[4], G, 0.02);
  }
}

/* ---- Jacobian ------------------------------------------------------------------------------- */

static void line_jacobian(void **state) {
  (void)state;
  const pneu_thermal models[] = {PNEU_THERMAL_ADIABATIC, PNEU_THERMAL_ISOTHERMAL};
  for (int m = 0; m < 2; ++m) {
    pneu_params p;
    line_test_params(&p, "", "P1", 3.0, 0.006, 6); /* restriction-fed, into chamber 1 */
    comp(&p.netlist, "supply", "restriction", "Pm", "L", "R2.supply", NULL);
    comp(&p.netlist, "drain", "line", "P2", "Pa", NULL, "line.drain"); /* node to node */
    p.line.drain.length = 2.0;
    p.line.drain.segments = 4;
    p.gas.thermal = models[m];
    pneu_circuit *c = malloc(sizeof *c);
    assert_non_null(c);
    init_checked(c, &p);
    const int n = c->L.n;
    double y[PNEU_MAX_STATES];
    pneu_circuit_initial(c, y);
    /* a pressure profile and flows in every regime (laminar, transition, turbulent) */
    int f = 0;
    for (int i = 0; i < c->net.nnodes; ++i)
      if (c->net.node[i].kind == PNEU_NODE_CHAMBER) y[c->net.node[i].ch.ip] = 2e5 + 3e4 * i;
    for (int k = 0; k < c->net.nedges; ++k)
      if (c->net.edge[k].ops->flow_is_state) y[c->net.edge[k].face.iq] = 1e-4 * pow(4.0, f++);
    y[c->L.x] = 0.2;
    double *J = malloc(sizeof(double) * n * n), fp[PNEU_MAX_STATES], fm[PNEU_MAX_STATES],
           yy[PNEU_MAX_STATES];
    assert_non_null(J);
    pneu_circuit_jacobian(c, 0.0, y, J);
    for (int j = 0; j < n; ++j) {
      memcpy(yy, y, sizeof(double) * n);
      const double h = 1e-6 * fmax(fabs(y[j]), c->scale[j]);
      yy[j] = y[j] + h;
      pneu_circuit_rhs(c, 0.0, yy, fp);
      yy[j] = y[j] - h;
      pneu_circuit_rhs(c, 0.0, yy, fm);
      for (int i = 0; i < n; ++i) {
        const double fd = (fp[i] - fm[i]) / (2 * h), an = J[i * n + j];
        const double tol = 1e-5 * fmax(fabs(fd), 1e-9 * (fabs(fp[i]) + 1.0) / c->scale[j]);
        if (!(fabs(an - fd) <= tol + 1e-6 * fabs(fd))) {
          print_error("model %d: J[%s][%s] = %.9g, central difference %.9g\n", m,
                      c->state_name[i], c->state_name[j], an, fd);
          fail();
        }
      }
    }
    free(J);
    free(c);
  }
}

/* ---- a line of zero length vanishes -------------------------------------------------------- */

/* examples/paper.json's reference netlist with the supply going through line.feed into P1 and
 * chamber 2 draining through line.drain, both of length 0 */
static void paper_with_lines(pneu_params *p, double feed, double drain) {
  load_example(p, "paper.json");
  pneu_netlist_def ref;
  pneu_netlist_reference(p->control.level, &ref);
  pneu_netlist_def *d = &p->netlist;
  *d = ref;
  for (int i = 0; i < d->n; ++i) {
    pneu_component_def *c = &d->c[i];
    if (strcmp(c->name, "supply") == 0) snprintf(c->b, sizeof c->b, "feed");
    if (strcmp(c->name, "drain_fast") == 0 || strcmp(c->name, "drain_slow") == 0)
      snprintf(c->a, sizeof c->a, "drain");
  }
  comp(d, "feed", "line", NULL, "P1", NULL, NULL);
  comp(d, "drain", "line", NULL, "P2", NULL, NULL);
  p->line.feed.length = feed;
  p->line.drain.length = drain;
}

static void zero_length_vanishes(void **state) {
  (void)state;
  pneu_params ref, lined;
  load_example(&ref, "paper.json");
  paper_with_lines(&lined, 0.0, 0.0);
  pneu_error err;
  assert_int_equal(pneu_params_validate(&lined, &err), PNEU_OK);
  pneu_trace a, b;
  pneu_result ra, rb;
  run_cycle(&ref, &a, &ra);
  run_cycle(&lined, &b, &rb);
  assert_int_equal(a.rows, b.rows);
  for (size_t r = 0; r < a.rows; ++r)
    for (int k = 0; k < PNEU_COL_COUNT; ++k)
      assert_close(pneu_trace_row(&a, r)[k], pneu_trace_row(&b, r)[k], 0.0);
  assert_close(ra.t_stop, rb.t_stop, 0.0);
  pneu_trace_free(&a);
  pneu_trace_free(&b);
  /* with 1 m of line each way the cycle changes: the lines are there (the drain line's volume
   * softens the cushion, so the carriage reaches the brake point sooner) */
  paper_with_lines(&lined, 1.0, 1.0);
  run_cycle(&lined, &b, &rb);
  print_message("reference stop %.4f s, with 1 m lines %.4f s\n", ra.t_stop, rb.t_stop);
  assert_lt(0.01, fabs(ra.t_stop - rb.t_stop));
  pneu_trace_free(&b);
}

static void body_channel(void **state) {
  (void)state;
  pneu_params p;
  paper_with_lines(&p, 0.5, 0.5);
  for (int ports = 0; ports < 2; ++ports) {
    p.cylinder.ports = ports;
    pneu_circuit *c = malloc(sizeof *c);
    assert_non_null(c);
    init_checked(c, &p);
    double W[2] = {0, 0};
    for (int i = 0; i < c->net.nnodes; ++i) {
      const pneu_node *nd = &c->net.node[i];
      if (strncmp(nd->name, "feed.", 5) == 0) W[0] += nd->ch.W0;
      if (strncmp(nd->name, "drain.", 6) == 0) W[1] += nd->ch.W0;
    }
    const double A = pneu_area_of_diameter(p.line.feed.d);
    assert_rel(W[0], A * 0.5, 1e-12);
    assert_rel(W[1], A * (0.5 + (ports ? p.cylinder.stroke : 0.0)), 1e-12);
    free(c);
  }
  /* one_end without a line to chamber 2: refused */
  pneu_params q;
  load_example(&q, "paper.json");
  q.cylinder.ports = PNEU_PORTS_ONE_END;
  pneu_error err;
  assert_int_not_equal(pneu_params_validate(&q, &err), PNEU_OK);
  assert_non_null(strstr(err.message, "cylinder.ports"));
}

/* ---- wall heat transfer -------------------------------------------------------------------- */

static void wall_relaxation(void **state) {
  (void)state;
  pneu_params p;
  pneu_params_default(&p);
  const pneu_gas *gas = &p.gas;
  const double V = 1e-4, A = 0.02, h = 50.0, Tw = gas->T_supply, T0 = 400.0, p0 = 4e5;
  const double m = p0 * V / (gas->R * T0), cv = gas->R / (gas->k - 1.0);
  const double tau = m * cv / (h * A);
  double pr = p0, T = T0;
  const int steps = 4000;
  const double dt = tau / steps;
  for (int s = 0; s < steps; ++s) { /* RK4 on (p, T) */
    double kp[4], kT[4], pp = pr, TT = T;
    for (int st = 0; st < 4; ++st) {
      pneu_chamber_energy_wall(gas, pp, TT, V, 0.0, 0.0, 0.0, h * A * (Tw - TT), &kp[st],
                               &kT[st]);
      const double f = st < 2 ? 0.5 : 1.0;
      if (st < 3) {
        pp = pr + f * dt * kp[st];
        TT = T + f * dt * kT[st];
      }
    }
    pr += dt / 6 * (kp[0] + 2 * kp[1] + 2 * kp[2] + kp[3]);
    T += dt / 6 * (kT[0] + 2 * kT[1] + 2 * kT[2] + kT[3]);
  }
  assert_rel(T, Tw + (T0 - Tw) * exp(-1.0), 1e-4);
  assert_rel(pr / T, p0 / T0, 1e-9); /* rigid and sealed: p/T = m·R/V stays */
}

static void cycle_of(const char *thermal, double h, pneu_result *r) {
  pneu_params p;
  load_example(&p, "paper.json");
  p.gas.thermal = strcmp(thermal, "energy") == 0 ? PNEU_THERMAL_ENERGY : PNEU_THERMAL_ISOTHERMAL;
  p.gas.h_wall = h;
  pneu_trace tr;
  run_cycle(&p, &tr, r);
  pneu_trace_free(&tr);
}

static void heat_transfer_limits(void **state) {
  (void)state;
  pneu_result e0, e1, iso, lo, hi;
  cycle_of("energy", 0.0, &e0);
  cycle_of("energy", 1e-9, &e1);
  cycle_of("isothermal", 0.0, &iso);
  cycle_of("energy", 1e3, &lo);
  cycle_of("energy", 1e5, &hi);
  print_message("stop: energy h=0 %.4f s %.2f mm; h=1e3 %.4f s %.2f mm; h=1e5 %.4f s %.2f mm; "
                "isothermal %.4f s %.2f mm\n",
                e0.t_stop, 1e3 * e0.x_stop, lo.t_stop, 1e3 * lo.x_stop, hi.t_stop,
                1e3 * hi.x_stop, iso.t_stop, 1e3 * iso.x_stop);
  /* h -> 0: the adiabatic-walls energy model, continuously */
  assert_close(e1.t_stop, e0.t_stop, 5e-5);
  assert_close(e1.x_stop, e0.x_stop, 1e-6);
  /* h -> infinity: the isothermal model, closer at 1e5 than at 1e3 */
  assert_close(hi.t_stop, iso.t_stop, 1e-3);
  assert_close(hi.x_stop, iso.x_stop, 1e-4);
  assert_lt(fabs(hi.t_stop - iso.t_stop), fabs(lo.t_stop - iso.t_stop));
}

/* ---- the 3 m drive (examples/long_stroke.json, docs/lines.md) ------------------------------- */

static void long_stroke_both_solvers(void **state) {
  (void)state;
  pneu_result r[2];
  for (int solver = 0; solver < 2; ++solver) {
    pneu_params p;
    load_example(&p, "long_stroke.json");
    p.sim.solver = solver;
    pneu_trace tr;
    run_cycle(&p, &tr, &r[solver]);
    assert_true(r[solver].stopped);
    pneu_report rep;
    pneu_error err;
    assert_int_equal(pneu_report_analyse(&tr, NULL, &rep, &err), PNEU_OK);
    for (int s = 0; s < PNEU_STAGE_COUNT; ++s) assert_true(rep.stage[s].present); /* five */
    assert_close(r[solver].x_stop, p.control.x_target, 0.5e-3); /* within ±0.5 mm */
    pneu_trace_free(&tr);
  }
  print_message("long stroke: bdf %.4f s %.3f mm, rk45 %.4f s %.3f mm\n", r[0].t_stop,
                1e3 * r[0].x_stop, r[1].t_stop, 1e3 * r[1].x_stop);
  assert_close(r[0].t_stop, r[1].t_stop, 1e-3);
  assert_close(r[0].x_stop, r[1].x_stop, 1e-4);
}

/* The cycle time converges as the drain line's segments grow (the feed line's a quarter of
 * them): within 1 ms of 32 segments from 12 on, and closer with each refinement. */
static void segment_convergence(void **state) {
  (void)state;
  const int N[] = {4, 8, 12, 32};
  double t[4];
  for (int i = 0; i < 4; ++i) {
    pneu_params p;
    load_example(&p, "long_stroke.json");
    p.line.drain.segments = N[i];
    p.line.feed.segments = N[i] / 4;
    pneu_trace tr;
    pneu_result r;
    run_cycle(&p, &tr, &r);
    pneu_trace_free(&tr);
    t[i] = r.t_stop;
    print_message("drain line in %2d segments: cycle %.5f s\n", N[i], t[i]);
  }
  assert_close(t[2], t[3], 1e-3);
  assert_lt(fabs(t[2] - t[3]), fabs(t[1] - t[3]));
  assert_lt(fabs(t[1] - t[3]), fabs(t[0] - t[3]));
}

/* With the switch points fixed, a longer drain line softens chamber 2's cushion: the carriage
 * reaches the brake point faster and the positioning error grows. */
static void drain_line_length(void **state) {
  (void)state;
  double prev_err = -1, prev_t = 1e9;
  for (double L = 0.0; L <= 4.0; L += 2.0) {
    pneu_params p;
    load_example(&p, "long_stroke.json");
    p.line.drain.length = L;
    pneu_trace tr;
    pneu_result r;
    run_cycle(&p, &tr, &r);
    pneu_trace_free(&tr);
    print_message("drain line %.0f m: cycle %.4f s, error %+.2f mm\n", L, r.t_stop,
                  1e3 * r.error);
    assert_lt(prev_err, r.error);
    assert_lt(r.t_stop, prev_t);
    prev_err = r.error;
    prev_t = r.t_stop;
  }
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(friction_factor),
      cmocka_unit_test(step_arrives_after_L_over_c),
      cmocka_unit_test(quarter_wave_resonance),
      cmocka_unit_test(two_lines_own_lengths),
      cmocka_unit_test(poiseuille),
      cmocka_unit_test(turbulent_friction),
      cmocka_unit_test(line_jacobian),
      cmocka_unit_test(zero_length_vanishes),
      cmocka_unit_test(body_channel),
      cmocka_unit_test(wall_relaxation),
      cmocka_unit_test(heat_transfer_limits),
      cmocka_unit_test(long_stroke_both_solvers),
      cmocka_unit_test(segment_convergence),
      cmocka_unit_test(drain_line_length),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
