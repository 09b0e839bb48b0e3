/*
 * The energy-balance chamber (gas.thermal = energy): closed forms and conservation.
 *  - a closed chamber compressed with adiabatic walls follows p·V^k = const and T·V^(k-1) = const;
 *  - a rigid chamber filled from a supply at T_s reaches the textbook filling temperature
 *    T = k·T_s / (1 + (k·T_s/T_0 - 1)·p_0/p)   (adiabatic filling from p_0, T_0);
 *  - mass and energy balances: m(t) - m(0) = ∫G dt and U(t) - U(0) = ∫(c_p·H - p·dV/dt) dt.
 */
#include "pneudrive/pneudrive.h"
#include "test_util.h"

static const pneu_gas air = {.R = 287, .k = 1.4, .T_supply = 293, .p_supply = 6e5,
                             .p_atm = 101325, .thermal = PNEU_THERMAL_ENERGY};

typedef struct chamber_state {
  double p, T, m_in, E_in; /* pressure, temperature, ∫G dt, ∫(c_p H - p dV/dt) dt */
} chamber_state;

/* The test chamber: volume V(t) = V0 (1 + a sin(w t)), fed from the supply through a
 * quadratic-law restriction opened to u (0: closed). */
typedef struct rig {
  double V0, a, w, u;
  pneu_restriction r;
} rig;

static void deriv(const rig *g, double t, const chamber_state *s, chamber_state *d) {
  const double V = g->V0 * (1 + g->a * sin(g->w * t));
  const double dV = g->V0 * g->a * g->w * cos(g->w * t);
  const double G = pneu_flow(&g->r, &air, g->u, air.p_supply, air.T_supply, s->p, s->T);
  const double H = pneu_enthalpy_flow(G, air.T_supply, s->T);
  pneu_chamber_energy(&air, s->p, s->T, V, dV, G, H, &d->p, &d->T);
  const double cp = air.k * air.R / (air.k - 1);
  d->m_in = G;
  d->E_in = cp * H - s->p * dV;
}

static void rk4(const rig *g, double t, double h, chamber_state *s) {
  chamber_state k1, k2, k3, k4, tmp;
#define AXPY(dst, base, kk, f)           \
  dst.p = base.p + (f) * kk.p;           \
  dst.T = base.T + (f) * kk.T;           \
  dst.m_in = base.m_in + (f) * kk.m_in; \
  dst.E_in = base.E_in + (f) * kk.E_in
  deriv(g, t, s, &k1);
  AXPY(tmp, (*s), k1, h / 2);
  deriv(g, t + h / 2, &tmp, &k2);
  AXPY(tmp, (*s), k2, h / 2);
  deriv(g, t + h / 2, &tmp, &k3);
  AXPY(tmp, (*s), k3, h);
  deriv(g, t + h, &tmp, &k4);
  s->p += h / 6 * (k1.p + 2 * k2.p + 2 * k3.p + k4.p);
  s->T += h / 6 * (k1.T + 2 * k2.T + 2 * k3.T + k4.T);
  s->m_in += h / 6 * (k1.m_in + 2 * k2.m_in + 2 * k3.m_in + k4.m_in);
  s->E_in += h / 6 * (k1.E_in + 2 * k2.E_in + 2 * k3.E_in + k4.E_in);
#undef AXPY
}

static rig make_rig(double a, double u) {
  rig g = {.V0 = 1e-4, .a = a, .w = 2 * PNEU_PI * 4, .u = u};
  g.r = (pneu_restriction){.law = PNEU_FLOW_QUADRATIC, .d = 1e-3, .xi = 65, .r_lam = 0.999};
  return g;
}

/* Closed chamber, volume oscillating ±40 %: isentropic. */
static void closed_chamber_isentropic(void **state) {
  (void)state;
  rig g = make_rig(0.4, 0.0);
  chamber_state s = {.p = 101325, .T = 293};
  const double V0 = g.V0, pv0 = s.p * pow(V0, air.k), tv0 = s.T * pow(V0, air.k - 1);
  for (int i = 0; i < 20000; ++i) {
    rk4(&g, i * 1e-5, 1e-5, &s);
    const double V = g.V0 * (1 + g.a * sin(g.w * (i + 1) * 1e-5));
    assert_rel(s.p * pow(V, air.k), pv0, 1e-9);
    assert_rel(s.T * pow(V, air.k - 1), tv0, 1e-9);
  }
}

/* Rigid chamber filled from the supply: the adiabatic filling temperature. */
static void filling_temperature(void **state) {
  (void)state;
  rig g = make_rig(0.0, 1.0);
  g.r.d = 4e-3;
  const double p0 = 101325, T0 = 293;
  chamber_state s = {.p = p0, .T = T0};
  for (int i = 0; i < 20000; ++i) {
    rk4(&g, i * 1e-5, 1e-5, &s);
    const double k = air.k, Ts = air.T_supply;
    const double expect = k * Ts / (1 + (k * Ts / T0 - 1) * p0 / s.p);
    assert_rel(s.T, expect, 1e-8);
  }
  assert_lt(4e5, s.p); /* it did fill */
  assert_lt(340, s.T); /* and heated well above the supply temperature */
}

/* Mass and energy balances with filling and a moving wall at once. */
static void mass_and_energy_balance(void **state) {
  (void)state;
  rig g = make_rig(0.3, 0.5);
  chamber_state s = {.p = 2e5, .T = 260};
  const double cv = air.R / (air.k - 1);
  double V = g.V0;
  const double m0 = s.p * V / (air.R * s.T), U0 = cv * m0 * s.T;
  for (int i = 0; i < 30000; ++i) rk4(&g, i * 1e-5, 1e-5, &s);
  V = g.V0 * (1 + g.a * sin(g.w * 30000 * 1e-5));
  const double m = s.p * V / (air.R * s.T), U = cv * m * s.T;
  assert_rel(m - m0, s.m_in, 1e-8);
  assert_rel(U - U0, s.E_in, 1e-8);
  assert_rel(U, s.p * V / (air.k - 1), 1e-12);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(closed_chamber_isentropic),
      cmocka_unit_test(filling_temperature),
      cmocka_unit_test(mass_and_energy_balance),
  };
  return cmocka_run_group_tests(tests, NULL, NULL);
}
