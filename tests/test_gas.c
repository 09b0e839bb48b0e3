/*
 * Tests of src/gas: restriction flow laws (flow.c) and chamber thermodynamics (chamber.c).
 *
 * Each test checks one physical fact against a closed form or an invariant, with the tolerance
 * stated at the assertion: closed forms of the three laws, continuity at Δp -> 0, at the laminar
 * ratio and at the choke point, antisymmetry, monotonicity, p·V^k = const under adiabatic
 * compression, and the mass balance ∫G dt = Δm for filled and moving chambers (RK4 in the test).
 */
#include "test_util.h"

#include "pneudrive/gas.h"

#define P_ATM_ 101325.0
#define P_SUP_ 6e5
#define T_SUP_ 293.0

static pneu_gas air(pneu_thermal thermal) {
  pneu_gas g = {0}; /* every field: pneu_gas grows (temp_factor) */
  g.R = 287.0;
  g.k = 1.4;
  g.T_supply = T_SUP_;
  g.p_supply = P_SUP_;
  g.p_atm = P_ATM_;
  g.thermal = thermal;
  return g;
}

/* One restriction per law, realistic for a 1 mm port. */
static pneu_restriction restriction(pneu_flow_law law) {
  pneu_restriction r = {0};
  r.law = law;
  r.d = 1e-3;
  r.xi = 2.0;
  r.C = 1e-8; /* 1 l/(s·bar) */
  r.b = 0.3;
  r.cd = 0.8;
  r.r_lam = 0.999;
  return r;
}

static const pneu_flow_law all_laws[] = {PNEU_FLOW_QUADRATIC, PNEU_FLOW_ISO6358,
                                         PNEU_FLOW_NOZZLE};
#define N_LAWS_ (sizeof all_laws / sizeof all_laws[0])

/* ---- flow laws: closed forms ------------------------------------------------------------- */

static void test_area(void **state) {
  (void)state;
  assert_rel(pneu_area_of_diameter(2e-3), PNEU_PI * 1e-6, 1e-15);
  assert_close(pneu_area_of_diameter(0.0), 0.0, 0.0);
}

static void test_quadratic_closed_form(void **state) {
  (void)state;
  const pneu_gas g = air(PNEU_THERMAL_ADIABATIC);
  const pneu_restriction r = restriction(PNEU_FLOW_QUADRATIC);
  const double pts[][3] = {{P_SUP_, P_ATM_, 293.0}, {P_SUP_, 4e5, 293.0}, {3e5, 2.9e5, 250.0},
                           {2e5, 1e3, 330.0}};
  const double u = 0.7;
  for (size_t i = 0; i < sizeof pts / sizeof pts[0]; ++i) {
    const double pu = pts[i][0], pd = pts[i][1], Tu = pts[i][2];
    const double f = u * PNEU_PI * r.d * r.d / 4.0;
    const double expect = f * sqrt((pu * pu - pd * pd) / (r.xi * g.R * Tu)) *
                          pow(pd / pu, (g.k - 1.0) / (2.0 * g.k));
    /* same formula, rearranged: agreement to rounding */
    assert_rel(pneu_flow(&r, &g, u, pu, Tu, pd, 300.0), expect, 1e-13);
  }
}

static void test_iso6358_choked_and_subsonic(void **state) {
  (void)state;
  const pneu_gas g = air(PNEU_THERMAL_ADIABATIC);
  const pneu_restriction r = restriction(PNEU_FLOW_ISO6358);
  const double pu = 5e5, Tu = 350.0, u = 0.6;
  const double choked = u * r.C * 1.185 * pu * sqrt(293.15 / Tu);
  /* r <= b: choked value, independent of pd */
  const double r_choked[] = {0.002, 0.1, 0.2, 0.29};
  for (size_t i = 0; i < sizeof r_choked / sizeof r_choked[0]; ++i)
    assert_rel(pneu_flow(&r, &g, u, pu, Tu, r_choked[i] * pu, Tu), choked, 1e-14);
  /* b < r < r_lam: the subsonic ellipse */
  const double r_sub[] = {0.35, 0.5, 0.8, 0.95, 0.998};
  for (size_t i = 0; i < sizeof r_sub / sizeof r_sub[0]; ++i) {
    const double s = (r_sub[i] - r.b) / (1.0 - r.b);
    assert_rel(pneu_flow(&r, &g, u, pu, Tu, r_sub[i] * pu, Tu), choked * sqrt(1.0 - s * s),
               1e-9); /* ψ is ill-conditioned near r = 1: r·pu/pu rounds by an ulp */
  }
}

static void test_nozzle_choked_and_subsonic(void **state) {
  (void)state;
  const pneu_gas g = air(PNEU_THERMAL_ADIABATIC);
  const pneu_restriction r = restriction(PNEU_FLOW_NOZZLE);
  const double pu = 6e5, Tu = 293.0;
  const double A = pneu_area_of_diameter(r.d);
  const double k = g.k;
  const double r_crit = pow(2.0 / (k + 1.0), k / (k - 1.0));
  const double G0 = pneu_flow(&r, &g, 1.0, pu, Tu, 1e3, Tu);
  /* textbook choked flow of air, 0.0404·cd·A·pu/sqrt(Tu): a 3-digit constant, so 0.5 % */
  assert_rel(G0, 0.0404 * r.cd * A * pu / sqrt(Tu), 5e-3);
  /* exact closed form cd·A·pu·sqrt(k/(R·Tu)·(2/(k+1))^((k+1)/(k-1))) to rounding */
  assert_rel(G0, r.cd * A * pu * sqrt(k / (g.R * Tu) * pow(2.0 / (k + 1.0), (k + 1.0) / (k - 1.0))),
             1e-12);
  /* below r*, the flow does not depend on pd */
  const double below[] = {0.999, 0.9, 0.5, 0.1, 1e-3};
  for (size_t i = 0; i < sizeof below / sizeof below[0]; ++i)
    assert_rel(pneu_flow(&r, &g, 1.0, pu, Tu, below[i] * r_crit * pu, Tu), G0, 1e-15);
  /* subsonic: Saint-Venant–Wantzel */
  const double rs[] = {0.6, 0.8, 0.95};
  for (size_t i = 0; i < sizeof rs / sizeof rs[0]; ++i) {
    const double x = rs[i];
    const double expect = 0.5 * r.cd * A * pu * sqrt(2.0 * k / ((k - 1.0) * g.R * Tu)) *
                          sqrt(pow(x, 2.0 / k) - pow(x, (k + 1.0) / k));
    assert_rel(pneu_flow(&r, &g, 0.5, pu, Tu, x * pu, Tu), expect, 1e-12);
  }
  /* choked flow scales with pu/sqrt(Tu) */
  assert_rel(pneu_flow(&r, &g, 1.0, 2.0 * pu, 4.0 * Tu, 1e3, Tu), G0, 1e-14);
}

/* ---- continuity ----------------------------------------------------------------------------- */

/* Δp -> 0: the flow vanishes and its slope dG/dΔp stays finite, the same from both sides. */
static void test_continuity_at_zero_dp(void **state) {
  (void)state;
  const pneu_gas g = air(PNEU_THERMAL_ADIABATIC);
  const double p = 3e5, T = 293.0;
  for (size_t i = 0; i < N_LAWS_; ++i) {
    const pneu_restriction r = restriction(all_laws[i]);
    assert_close(pneu_flow(&r, &g, 1.0, p, T, p, T), 0.0, 0.0);
    const double s_ref = pneu_flow(&r, &g, 1.0, p + 1.0, T, p, T) / 1.0;
    assert_lt(0.0, s_ref);
    for (double delta = 1.0; delta >= 1e-6; delta /= 10.0) {
      const double dplus = (p + delta) - p; /* exact step actually taken */
      const double dminus = p - (p - delta);
      const double s_plus = pneu_flow(&r, &g, 1.0, p + delta, T, p, T) / dplus;
      const double s_minus = pneu_flow(&r, &g, 1.0, p - delta, T, p, T) / -dminus;
      /* bounded and converging: within 1e-6 of the 1 Pa slope, from both sides (the
       * linearised flow is exactly linear in Δp at equal temperatures, so only rounding) */
      assert_rel(s_plus, s_ref, 1e-6);
      assert_rel(s_minus, s_ref, 1e-6);
    }
  }
}

/* At r = r_lam the law and its linearisation meet: values one ulp of r apart agree. */
static void test_continuity_at_r_lam(void **state) {
  (void)state;
  const pneu_gas g = air(PNEU_THERMAL_ADIABATIC);
  const double pu = 524288.0; /* 2^19 Pa: pd/pu is then exact, so pd_c/pu == r_lam */
  const double T = 293.0;
  for (size_t i = 0; i < N_LAWS_; ++i) {
    const pneu_restriction r = restriction(all_laws[i]);
    const double pd_c = r.r_lam * pu;
    const double left = pneu_flow(&r, &g, 1.0, pu, T, pd_c, T);
    const double right = pneu_flow(&r, &g, 1.0, pu, T, nextafter(pd_c, 2.0 * pu), T);
    assert_lt(0.0, right);
    assert_rel(left, right, 1e-12);
    /* inside the zone, linear in (1 - r) down to zero */
    const double x = 0.9996;
    assert_rel(pneu_flow(&r, &g, 1.0, pu, T, x * pu, T), left * (1.0 - x) / (1.0 - r.r_lam),
               1e-12);
  }
}

/* A restriction's r_lam outside (0, 1) falls back to 0.999. */
static void test_default_r_lam(void **state) {
  (void)state;
  const pneu_gas g = air(PNEU_THERMAL_ADIABATIC);
  const double bad[] = {0.0, -1.0, 1.0, 2.0};
  for (size_t i = 0; i < N_LAWS_; ++i) {
    const pneu_restriction r = restriction(all_laws[i]);
    const double ref = pneu_flow(&r, &g, 1.0, 3e5, 293.0, 2.9995e5, 293.0);
    for (size_t j = 0; j < sizeof bad / sizeof bad[0]; ++j) {
      pneu_restriction rb = r;
      rb.r_lam = bad[j];
      assert_close(pneu_flow(&rb, &g, 1.0, 3e5, 293.0, 2.9995e5, 293.0), ref, 0.0);
    }
  }
}

/* Choke point: ISO 6358 at r = b and the nozzle at r = r*; both laws have zero slope there. */
static void test_continuity_at_choke(void **state) {
  (void)state;
  const pneu_gas g = air(PNEU_THERMAL_ADIABATIC);
  const double pu = 5e5, T = 293.0, h = 1e-7;
  const pneu_restriction iso = restriction(PNEU_FLOW_ISO6358);
  const pneu_restriction noz = restriction(PNEU_FLOW_NOZZLE);
  const double r_crit = pow(2.0 / (g.k + 1.0), g.k / (g.k - 1.0));
  const double crit[2] = {iso.b, r_crit};
  const pneu_restriction *rs[2] = {&iso, &noz};
  for (int i = 0; i < 2; ++i) {
    const double below = pneu_flow(rs[i], &g, 1.0, pu, T, (crit[i] - h) * pu, T);
    const double above = pneu_flow(rs[i], &g, 1.0, pu, T, (crit[i] + h) * pu, T);
    /* a jump would show at O(1); a kink at O(h) = 1e-7; zero slope leaves O(h²) */
    assert_rel(below, above, 1e-10);
  }
}

/* ---- symmetry, zero, monotonicity ----------------------------------------------------------- */

static void test_antisymmetry(void **state) {
  (void)state;
  const pneu_gas g = air(PNEU_THERMAL_ADIABATIC);
  /* choked, subsonic, laminar zone, different temperatures */
  const double cases[][4] = {{P_SUP_, 293.0, P_ATM_, 250.0},
                             {4e5, 310.0, 3e5, 280.0},
                             {3e5, 293.0, 2.9999e5, 293.0},
                             {1.2e5, 220.0, 1.19e5, 380.0},
                             {P_ATM_, 293.0, P_SUP_, 293.0}};
  for (size_t i = 0; i < N_LAWS_; ++i) {
    const pneu_restriction r = restriction(all_laws[i]);
    for (size_t j = 0; j < sizeof cases / sizeof cases[0]; ++j) {
      const double *c = cases[j];
      const double ab = pneu_flow(&r, &g, 0.8, c[0], c[1], c[2], c[3]);
      const double ba = pneu_flow(&r, &g, 0.8, c[2], c[3], c[0], c[1]);
      assert_close(ab, -ba, 0.0); /* exact */
      /* positive from the higher pressure */
      if (c[0] > c[2]) assert_lt(0.0, ab);
      else assert_lt(ab, 0.0);
      /* outside the laminar zone the downstream temperature plays no part */
      if (fmin(c[0], c[2]) / fmax(c[0], c[2]) > r.r_lam) continue;
      const double T_other = 500.0;
      const double ab2 = c[0] > c[2] ? pneu_flow(&r, &g, 0.8, c[0], c[1], c[2], T_other)
                                     : pneu_flow(&r, &g, 0.8, c[0], T_other, c[2], c[3]);
      assert_close(ab2, ab, 0.0);
    }
  }
}

/* Between gases of different temperature the flow is C1 through Δp = 0: the slopes from both
 * sides agree (the laminar zone blends the upstream temperature into the mean), and at the
 * edge of the zone it is still continuous. */
static void test_smooth_at_zero_between_temperatures(void **state) {
  (void)state;
  const pneu_gas g = air(PNEU_THERMAL_ADIABATIC);
  for (size_t i = 0; i < N_LAWS_; ++i) {
    const pneu_restriction r = restriction(all_laws[i]);
    const double p0 = P_ATM_, Ta = 176.0, Tb = 293.0;
    const double d = 1e-3; /* [Pa] */
    const double up = pneu_flow(&r, &g, 1.0, p0 + d, Ta, p0, Tb) / d;
    const double down = pneu_flow(&r, &g, 1.0, p0 - d, Ta, p0, Tb) / -d;
    assert_rel(up, down, 1e-4);
    const double pe = p0 / r.r_lam; /* edge of the zone, upstream pressure pe */
    const double inside = pneu_flow(&r, &g, 1.0, pe * (1 - 1e-12), Ta, p0, Tb);
    const double outside = pneu_flow(&r, &g, 1.0, pe * (1 + 1e-12), Ta, p0, Tb);
    assert_rel(inside, outside, 1e-8); /* a step of 2e-12 in p moves G by ~2e-9 */
  }
}

/* A datasheet nominal flow of 500 l/min (ANR) gives a conductance whose ISO 6358 flow at
 * 6 -> 5 bar gauge and T0 is 500 l/min of reference air again. */
static void test_nominal_flow(void **state) {
  (void)state;
  const pneu_gas g = air(PNEU_THERMAL_ADIABATIC);
  pneu_restriction r = restriction(PNEU_FLOW_ISO6358);
  r.b = 0.3;
  const double qn = 500e-3 / 60.0; /* [m³/s] */
  r.C = pneu_iso_conductance(qn, r.b);
  const double G = pneu_flow(&r, &g, 1.0, 7.01325e5, 293.15, 6.01325e5, 293.15);
  assert_rel(G / 1.185, qn, 1e-12);
  assert_rel(r.C * 1e5 * 1e3, 1.964, 1e-3); /* ≈ 1.96 l/(s·bar), the usual datasheet size */
  /* b above the 6 -> 5 bar ratio: the nominal point is choked, q_nN = C·p1 */
  assert_rel(pneu_iso_conductance(qn, 0.9), qn / 7.01325e5, 1e-12);
}

static void test_zero_flow(void **state) {
  (void)state;
  const pneu_gas g = air(PNEU_THERMAL_ADIABATIC);
  for (size_t i = 0; i < N_LAWS_; ++i) {
    const pneu_restriction r = restriction(all_laws[i]);
    /* closed (or negative) opening: exactly 0 whatever the pressures */
    assert_close(pneu_flow(&r, &g, 0.0, P_SUP_, 293.0, P_ATM_, 293.0), 0.0, 0.0);
    assert_close(pneu_flow(&r, &g, -0.3, P_SUP_, 293.0, P_ATM_, 293.0), 0.0, 0.0);
    /* equal pressures: exactly 0, even at different temperatures */
    assert_close(pneu_flow(&r, &g, 1.0, 4e5, 250.0, 4e5, 350.0), 0.0, 0.0);
  }
}

/* G grows strictly with pu at fixed pd, across laminar, subsonic and choked regimes. */
static void test_monotone_in_pu(void **state) {
  (void)state;
  const pneu_gas g = air(PNEU_THERMAL_ADIABATIC);
  const double pd = P_ATM_, T = 293.0;
  for (size_t i = 0; i < N_LAWS_; ++i) {
    const pneu_restriction r = restriction(all_laws[i]);
    double prev = 0.0;
    for (int j = 1; j <= 400; ++j) {
      const double pu = pd * (1.0 + pow(10.0, 6.0 * (j / 400.0) - 5.0)); /* 1.00001 .. 11 pd */
      const double G = pneu_flow(&r, &g, 1.0, pu, T, pd, T);
      assert_lt(prev, G);
      prev = G;
    }
  }
}

/* Non-positive pressures (a solver's overshooting trial state) give finite results. */
static void test_nonpositive_pressure_finite(void **state) {
  (void)state;
  const pneu_gas g = air(PNEU_THERMAL_ADIABATIC);
  const double ps[] = {0.0, -1e5, 1e-300};
  for (size_t i = 0; i < N_LAWS_; ++i) {
    const pneu_restriction r = restriction(all_laws[i]);
    for (size_t j = 0; j < sizeof ps / sizeof ps[0]; ++j) {
      const double G1 = pneu_flow(&r, &g, 1.0, P_SUP_, 293.0, ps[j], 293.0);
      const double G2 = pneu_flow(&r, &g, 1.0, ps[j], 0.0, P_ATM_, 293.0);
      const double G3 = pneu_flow(&r, &g, 1.0, ps[j], -5.0, ps[j], 293.0);
      assert_true(isfinite(G1) && G1 > 0.0);
      assert_true(isfinite(G2) && G2 < 0.0);
      assert_close(G3, 0.0, 0.0);
    }
  }
  assert_true(isfinite(pneu_gas_temperature(&g, 0.0)));
  assert_true(isfinite(pneu_gas_temperature(&g, -1e5)));
  assert_true(isfinite(pneu_chamber_dpdt(&g, -1e5, 1e-4, 1e-3, 1e-3)));
  assert_true(isfinite(pneu_chamber_mass(&g, 0.0, 1e-4)));
}

/* ---- chamber ------------------------------------------------------------------------------- */

static void test_temperature(void **state) {
  (void)state;
  const pneu_gas ga = air(PNEU_THERMAL_ADIABATIC);
  const pneu_gas gi = air(PNEU_THERMAL_ISOTHERMAL);
  assert_rel(pneu_gas_temperature(&ga, P_SUP_), T_SUP_, 1e-15);
  /* (k-1)/k, not the listing's k-1/k: T(p_a) = 293·(101325/6e5)^(2/7) = 176.27 K */
  assert_rel(pneu_gas_temperature(&ga, P_ATM_), T_SUP_ * pow(P_ATM_ / P_SUP_, 0.4 / 1.4), 1e-14);
  assert_close(pneu_gas_temperature(&ga, P_ATM_), 176.27, 0.005);
  assert_close(pneu_gas_temperature(&gi, P_ATM_), T_SUP_, 0.0);
  /* dp/dt closed forms: rigid chamber k·R·T·G/V; closed moving chamber -k·p·V'/V */
  assert_rel(pneu_chamber_dpdt(&ga, P_SUP_, 1e-4, 0.0, 1e-3), 1.4 * 287.0 * T_SUP_ * 1e-3 / 1e-4,
             1e-14);
  assert_rel(pneu_chamber_dpdt(&gi, 3e5, 1e-4, 0.0, 1e-3), 287.0 * T_SUP_ * 1e-3 / 1e-4, 1e-14);
  assert_rel(pneu_chamber_dpdt(&ga, 3e5, 1e-4, 2e-3, 0.0), -1.4 * 3e5 * 2e-3 / 1e-4, 1e-14);
  assert_rel(pneu_chamber_dpdt(&gi, 3e5, 1e-4, 2e-3, 0.0), -3e5 * 2e-3 / 1e-4, 1e-14);
  /* mass at the supply state: p·V/(R·T) */
  assert_rel(pneu_chamber_mass(&ga, P_SUP_, 1e-4), P_SUP_ * 1e-4 / (287.0 * T_SUP_), 1e-15);
}

/* A chamber ODE in the test: state y = (p, ∫G dt), volume V(t) prescribed. */
typedef struct chamber_case {
  pneu_gas gas;
  const pneu_restriction *r; /* NULL: closed chamber, G = 0 */
  double V0;                 /* [m³] */
  double dV_lin;             /* [m³/s] linear volume rate */
  double V_amp;              /* [-] relative amplitude of a sinusoidal volume change */
  double omega;              /* [rad/s] */
} chamber_case;

static double volume(const chamber_case *c, double t) {
  return c->V0 * (1.0 + c->V_amp * sin(c->omega * t)) + c->dV_lin * t;
}

static double volume_rate(const chamber_case *c, double t) {
  return c->V0 * c->V_amp * c->omega * cos(c->omega * t) + c->dV_lin;
}

static void chamber_rhs(const chamber_case *c, double t, const double y[2], double dy[2]) {
  double G = 0.0;
  if (c->r) {
    /* connected to the supply; flows back when the chamber is above it */
    G = pneu_flow(c->r, &c->gas, 1.0, c->gas.p_supply, c->gas.T_supply, y[0],
                  pneu_gas_temperature(&c->gas, y[0]));
  }
  dy[0] = pneu_chamber_dpdt(&c->gas, y[0], volume(c, t), volume_rate(c, t), G);
  dy[1] = G;
}

static void rk4_step(const chamber_case *c, double t, double h, double y[2]) {
  double k1[2], k2[2], k3[2], k4[2], yt[2];
  chamber_rhs(c, t, y, k1);
  for (int i = 0; i < 2; ++i) yt[i] = y[i] + 0.5 * h * k1[i];
  chamber_rhs(c, t + 0.5 * h, yt, k2);
  for (int i = 0; i < 2; ++i) yt[i] = y[i] + 0.5 * h * k2[i];
  chamber_rhs(c, t + 0.5 * h, yt, k3);
  for (int i = 0; i < 2; ++i) yt[i] = y[i] + h * k3[i];
  chamber_rhs(c, t + h, yt, k4);
  for (int i = 0; i < 2; ++i) y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
}

/* Closed chamber, V shrinking linearly to 40 %: p·V^k (adiabatic) and p·V (isothermal) const. */
static void test_closed_compression(void **state) {
  (void)state;
  const pneu_thermal models[] = {PNEU_THERMAL_ADIABATIC, PNEU_THERMAL_ISOTHERMAL};
  for (int m = 0; m < 2; ++m) {
    chamber_case c = {air(models[m]), NULL, 1e-4, 0.0, 0.0, 0.0};
    const double t_end = 0.1;
    const int n = 2000;
    c.dV_lin = -0.6 * c.V0 / t_end;
    const double n_exp = models[m] == PNEU_THERMAL_ADIABATIC ? c.gas.k : 1.0;
    double y[2] = {P_ATM_, 0.0};
    const double inv0 = y[0] * pow(volume(&c, 0.0), n_exp);
    for (int i = 0; i < n; ++i) {
      const double t = t_end * i / n;
      rk4_step(&c, t, t_end / n, y);
      assert_rel(y[0] * pow(volume(&c, t + t_end / n), n_exp), inv0, 1e-6);
    }
    /* and the compression really happened: p rose by 2.5^n */
    assert_rel(y[0], P_ATM_ * pow(2.5, n_exp), 1e-6);
    assert_close(y[1], 0.0, 0.0);
  }
}

/* Run a chamber from p_atm, return the final relative mass-balance error and check progress. */
static void check_mass_balance(const chamber_case *c, double t_end, int n) {
  double y[2] = {P_ATM_, 0.0};
  const double m0 = pneu_chamber_mass(&c->gas, y[0], volume(c, 0.0));
  double max_err = 0.0;
  for (int i = 0; i < n; ++i) {
    const double t = t_end * i / n;
    rk4_step(c, t, t_end / n, y);
    const double dm = pneu_chamber_mass(&c->gas, y[0], volume(c, t + t_end / n)) - m0;
    /* ∫G dt = m(t) - m(0) along the way, relative to the chamber's mass scale */
    const double err = fabs(y[1] - dm) / pneu_chamber_mass(&c->gas, P_SUP_, c->V0);
    if (err > max_err) max_err = err;
  }
  const double dm = pneu_chamber_mass(&c->gas, y[0], volume(c, t_end)) - m0;
  assert_rel(y[1], dm, 1e-6);
  assert_close(max_err, 0.0, 1e-6);
  /* the chamber really filled: most of the way to supply */
  assert_lt(0.5 * (pneu_chamber_mass(&c->gas, P_SUP_, volume(c, t_end)) - m0), dm);
}

static void test_mass_balance_rigid(void **state) {
  (void)state;
  const pneu_thermal models[] = {PNEU_THERMAL_ADIABATIC, PNEU_THERMAL_ISOTHERMAL};
  for (size_t i = 0; i < N_LAWS_; ++i) {
    const pneu_restriction r = restriction(all_laws[i]);
    for (int m = 0; m < 2; ++m) {
      const chamber_case c = {air(models[m]), &r, 1e-4, 0.0, 0.0, 0.0};
      check_mass_balance(&c, 1.5, 15000);
    }
  }
}

static void test_mass_balance_moving(void **state) {
  (void)state;
  const pneu_thermal models[] = {PNEU_THERMAL_ADIABATIC, PNEU_THERMAL_ISOTHERMAL};
  for (size_t i = 0; i < N_LAWS_; ++i) {
    const pneu_restriction r = restriction(all_laws[i]);
    for (int m = 0; m < 2; ++m) {
      /* volume oscillating ±40 % at 4 Hz: flow in and back out towards the supply */
      const chamber_case c = {air(models[m]), &r, 1e-4, 0.0, 0.4, 2.0 * PNEU_PI * 4.0};
      check_mass_balance(&c, 1.5, 30000);
    }
  }
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_area),
      cmocka_unit_test(test_quadratic_closed_form),
      cmocka_unit_test(test_iso6358_choked_and_subsonic),
      cmocka_unit_test(test_nozzle_choked_and_subsonic),
      cmocka_unit_test(test_continuity_at_zero_dp),
      cmocka_unit_test(test_continuity_at_r_lam),
      cmocka_unit_test(test_default_r_lam),
      cmocka_unit_test(test_continuity_at_choke),
      cmocka_unit_test(test_antisymmetry),
      cmocka_unit_test(test_smooth_at_zero_between_temperatures),
      cmocka_unit_test(test_nominal_flow),
      cmocka_unit_test(test_zero_flow),
      cmocka_unit_test(test_monotone_in_pu),
      cmocka_unit_test(test_nonpositive_pressure_finite),
      cmocka_unit_test(test_temperature),
      cmocka_unit_test(test_closed_compression),
      cmocka_unit_test(test_mass_balance_rigid),
      cmocka_unit_test(test_mass_balance_moving),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
