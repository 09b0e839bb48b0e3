/*
 * Mass flow through a restriction (include/pneudrive/gas.h), article eqs. (12)-(16).
 *
 * Notation: pu, Tu upstream pressure and temperature, pd downstream pressure, r = pd/pu in (0, 1),
 * u the opening (0 closed, 1 nominal), f = π d²/4 the nominal area, R and k the gas constant and
 * adiabatic exponent. All three laws have the form G = pu·φ(r)/sqrt(Tu) at a fixed opening.
 *
 * PNEU_FLOW_QUADRATIC, the article's law (eqs. 12-16): quadratic resistance ξ with the factor
 * (pd/pu)^((k-1)/(2k)) the article adds for the temperature drop across the restriction,
 *     G = u·f·sqrt((pu² - pd²)/(ξ·R·Tu))·(pd/pu)^((k-1)/(2k)).
 * It has no choking: the flow keeps growing with pu - pd, as in the article.
 *
 * PNEU_FLOW_ISO6358: sonic conductance C [m³/(s·Pa)] and critical ratio b,
 *     G = u·C·ρ0·pu·sqrt(T0/Tu)·ψ(r),  ψ = 1 (r <= b),  ψ = sqrt(1 - ((r - b)/(1 - b))²) (r > b),
 * with the standard reference atmosphere ρ0 = 1.185 kg/m³, T0 = 293.15 K.
 *
 * PNEU_FLOW_NOZZLE: isentropic nozzle (Saint-Venant–Wantzel) with discharge coefficient cd,
 *     G = u·cd·f·pu·sqrt(2k/((k-1)·R·Tu))·sqrt(r^(2/k) - r^((k+1)/k))  for r > r*,
 * choked at its value at r* = (2/(k+1))^(k/(k-1)) for r <= r*, the maximum of the subsonic
 * expression, so G and dG/dr are continuous at the choke point.
 *
 * Assumptions: ideal gas, adiabatic flow through the restriction, the upstream state is the
 * stagnation state (the chamber velocity is negligible), the downstream jet is at pd.
 *
 * Laminar zone. Every law above has dG/dpd -> infinity as r -> 1 (G ~ sqrt(1 - r)), which makes the
 * right-hand side of the chamber equations non-Lipschitz at Δp = 0: implicit solvers see an
 * infinite Jacobian and stall when two volumes equalise. Physically, the flow at very small Δp is
 * laminar, G ∝ Δp. So for r > r_lam the flow is linearised in (1 - r),
 *     G(r) = G(r_lam)·(1 - r)/(1 - r_lam),
 * which is continuous at r_lam (equal values, a finite kink in slope) and goes to 0 with finite
 * slope at Δp = 0. r_lam is the restriction's value; outside (0, 1) the default 0.999 is used.
 *
 * Direction: the port with the higher pressure is upstream and gives Tu. The flow is computed for
 * the ordered pair and its sign applied afterwards, so swapping the ports negates it exactly.
 * Non-positive pressures are treated as a tiny positive pressure and non-positive temperatures as
 * a tiny positive temperature, so the result stays finite (a solver's trial state may overshoot);
 * NaN inputs propagate.
 */
#include <math.h>
#include <stddef.h>

#include "pneudrive/gas.h"

/** [kg/m³] ISO 6358 reference density ρ0. */
#define PNEU_ISO_RHO0_ 1.185
/** [K] ISO 6358 reference temperature T0. */
#define PNEU_ISO_T0_ 293.15
/** [-] default laminar ratio when the restriction's r_lam is outside (0, 1). */
#define PNEU_R_LAM_DEFAULT_ 0.999
/** [Pa] floor for pressures, far below any physical state of the drive. */
#define PNEU_P_FLOOR_ PNEU_GAS_P_FLOOR /* pneudrive/gas.h */
/** [K] floor for temperatures. */
#define PNEU_T_FLOOR_ 1e-6

double pneu_area_of_diameter(double d) { return 0.25 * PNEU_PI * d * d; }

static double floor_to(double x, double lo) { return x < lo ? lo : x; }

/* A law at pressure ratio ratio in (0, 1), pu > 0, Tu > 0, u > 0, written G = uB·pu·φ(ratio)
 * with uB ∝ Tu^(-1/2): returns q = uB·φ and, if uB_dphi is not NULL, stores uB·φ' there. tf: the
 * quadratic law's ratio^((k-1)/(2k)) if the caller knows it, else < 0.
 *   quadratic  φ = sqrt(1 - r²)·r^β (β = (k-1)/(2k), or 0 without the temperature factor),
 *              φ' = φ·(β/r - r/(1 - r²))
 *   ISO 6358   φ = ψ(r) = sqrt(1 - s²), s = (r - b)/(1 - b) for r > b, else 1;
 *              φ' = -s/((1 - b)·sqrt(1 - s²))
 *   nozzle     φ = sqrt(g), g = r^(2/k) - r^((k+1)/k) for r > r*, else g(r*); φ' = g'/(2φ) */
static inline double law_q(const pneu_restriction *r, const pneu_gas *gas, double u, double Tu,
                           double ratio, double tf, double *uB_dphi) {
  const double k = gas->k;
  double q = 0.0, qd = 0.0;
  switch (r->law) {
  case PNEU_FLOW_QUADRATIC: {
    const double beta = gas->temp_factor == 0 ? (k - 1.0) / (2.0 * k) : 0.0;
    const double one_m_r2 = 1.0 - ratio * ratio;
    q = u * pneu_area_of_diameter(r->d) * sqrt(one_m_r2 / (r->xi * gas->R * Tu));
    if (beta != 0.0) q *= tf >= 0.0 ? tf : pow(ratio, beta);
    if (uB_dphi) qd = q * (beta / ratio - ratio / one_m_r2);
    break;
  }
  case PNEU_FLOW_ISO6358: {
    const double uB = u * r->C * PNEU_ISO_RHO0_ * sqrt(PNEU_ISO_T0_ / Tu);
    q = uB;
    if (ratio > r->b) {
      const double s = (ratio - r->b) / (1.0 - r->b);
      const double psi = sqrt(fmax(0.0, 1.0 - s * s));
      q = uB * psi;
      if (uB_dphi && psi > 0.0) qd = -uB * s / ((1.0 - r->b) * psi);
    }
    break;
  }
  case PNEU_FLOW_NOZZLE: {
    const double r_crit = pow(2.0 / (k + 1.0), k / (k - 1.0));
    const double re = ratio > r_crit ? ratio : r_crit;
    const double g = pow(re, 2.0 / k) - pow(re, (k + 1.0) / k);
    const double uB =
        u * r->cd * pneu_area_of_diameter(r->d) * sqrt(2.0 * k / ((k - 1.0) * gas->R * Tu));
    const double phi = sqrt(fmax(0.0, g));
    q = uB * phi;
    if (uB_dphi && ratio > r_crit && g > 0.0)
      qd = uB * (2.0 / k * pow(re, 2.0 / k - 1.0) - (k + 1.0) / k * pow(re, 1.0 / k)) /
           (2.0 * phi);
    break;
  }
  }
  if (uB_dphi) *uB_dphi = qd;
  return q;
}

/* The flow from a to b and, if d is not NULL, its partial derivatives: the one implementation
 * behind pneu_flow, pneu_flow_sigma and pneu_flow_partials. With G = uB·pu·φ(r) (law_q):
 *   ∂G/∂pu = uB·(φ - r·φ'),  ∂G/∂pd = uB·φ',  ∂G/∂Tu = -G/(2 Tu),  ∂G/∂u = G/u;
 * in the laminar zone G = qe·(pu - pd), qe = uB(Te)·φ(r_lam)/(1 - r_lam), with the blended
 * temperature Te = w·Tu + (1 - w)·(Tu + Td)/2, w = (1 - r)/(1 - r_lam). A floored pressure or
 * temperature has zero derivative; at Δp = 0 the laminar slope applies. */
static inline double flow_eval(const pneu_restriction *r, const pneu_gas *gas, double u,
                               double p_a, double T_a, double s_a, double p_b, double T_b,
                               double s_b, pneu_flow_d *d) {
  if (d) *d = (pneu_flow_d){0};
  if (!(u > 0.0)) return 0.0;
  const double ka = p_a < PNEU_P_FLOOR_ ? 0.0 : 1.0, kb = p_b < PNEU_P_FLOOR_ ? 0.0 : 1.0;
  p_a = floor_to(p_a, PNEU_P_FLOOR_);
  p_b = floor_to(p_b, PNEU_P_FLOOR_);
  if (!d && p_a == p_b) return 0.0;

  const int forward = p_a >= p_b;
  const double pu = forward ? p_a : p_b;
  const double pd = forward ? p_b : p_a;
  const double Tu_raw = forward ? T_a : T_b;
  const double kT = Tu_raw < PNEU_T_FLOOR_ ? 0.0 : 1.0;
  const double Tu = floor_to(Tu_raw, PNEU_T_FLOOR_);
  const double ratio = pd / pu;

  const double r_lam = (r->r_lam > 0.0 && r->r_lam < 1.0) ? r->r_lam : PNEU_R_LAM_DEFAULT_;
  double G, dpu = 0.0, dpd = 0.0, dTu = 0.0, dTd = 0.0;
  if (ratio > r_lam) {
    /* (pu - pd)/pu rather than 1 - ratio: the subtraction is exact here (pd > pu/2), so the
     * slope near Δp = 0 keeps full precision instead of losing it to the rounding of ratio. */
    /* Inside the zone the upstream temperature blends into the mean of both ports as Δp → 0
     * (weight w): the flow stays continuous at r_lam and gets the same slope from both sides
     * at Δp = 0, even between gases of different temperature (a kink there makes a Newton
     * iteration on a tiny chamber near p_a bounce). */
    const double q = law_q(r, gas, u, Tu, r_lam, -1.0, NULL);
    const double Td = floor_to(forward ? T_b : T_a, PNEU_T_FLOOR_);
    const double w = ((pu - pd) / pu) / (1.0 - r_lam);
    const double Tm = 0.5 * (Tu + Td), Te = w * Tu + (1.0 - w) * Tm;
    const double qe = q / (1.0 - r_lam) * sqrt(Tu / Te);
    G = qe * (pu - pd);
    if (d) {
      const double dw_dpu = pd / (pu * pu * (1.0 - r_lam)), dw_dpd = -1.0 / (pu * (1.0 - r_lam));
      const double h = -0.5 * G / Te;
      dpu = qe + h * (Tu - Tm) * dw_dpu;
      dpd = -qe + h * (Tu - Tm) * dw_dpd;
      dTu = h * (w + 0.5 * (1.0 - w)) * kT;
      dTd = h * 0.5 * (1.0 - w);
    }
  } else {
    const double tf = s_a > 0.0 && s_b > 0.0 ? (forward ? s_b / s_a : s_a / s_b) : -1.0;
    double qd = 0.0;
    const double q = law_q(r, gas, u, Tu, ratio, tf, d ? &qd : NULL);
    G = q * pu;
    if (d) {
      dpu = q - ratio * qd;
      dpd = qd;
      dTu = -0.5 * G / Tu * kT;
    }
  }
  if (d) {
    if (forward) {
      *d = (pneu_flow_d){.G = G, .dpa = ka * dpu, .dpb = kb * dpd, .dTa = dTu, .dTb = dTd};
    } else {
      *d = (pneu_flow_d){.G = -G, .dpa = -ka * dpd, .dpb = -kb * dpu, .dTa = -dTd, .dTb = -dTu};
    }
    d->du = d->G / u;
  }
  return forward ? G : -G;
}

double pneu_flow(const pneu_restriction *r, const pneu_gas *gas, double u, double p_a, double T_a,
                 double p_b, double T_b) {
  return flow_eval(r, gas, u, p_a, T_a, -1.0, p_b, T_b, -1.0, NULL);
}

double pneu_flow_sigma(const pneu_restriction *r, const pneu_gas *gas, double u, double p_a,
                       double T_a, double s_a, double p_b, double T_b, double s_b) {
  return flow_eval(r, gas, u, p_a, T_a, s_a, p_b, T_b, s_b, NULL);
}

pneu_flow_d pneu_flow_partials(const pneu_restriction *r, const pneu_gas *gas, double u,
                               double p_a, double T_a, double p_b, double T_b) {
  pneu_flow_d d;
  flow_eval(r, gas, u, p_a, T_a, -1.0, p_b, T_b, -1.0, &d);
  return d;
}

double pneu_iso_conductance(double qn, double b) {
  const double p1 = 7.01325e5, p2 = 6.01325e5, r = p2 / p1;
  const double s = r > b ? (r - b) / (1.0 - b) : 0.0;
  return qn / (p1 * sqrt(1.0 - s * s));
}
