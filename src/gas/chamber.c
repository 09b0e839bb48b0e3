/*
 * Variable-volume gas chamber (include/pneudrive/gas.h), article eqs. (9)-(13).
 *
 * Temperature. Adiabatic model, the article's relation for every point of the circuit:
 *     T(p) = T_м·(p/p_м)^((k-1)/k).
 * The listing writes the exponent as (k-1/k), a precedence misprint read here as (k-1)/k.
 * Isothermal model: T = T_м.
 *
 * Pressure. For a chamber of volume V, with net mass inflow G and volume rate dV/dt,
 *     dp/dt = n·R·T(p)·G/V - n·p·(dV/dt)/V,   n = k (adiabatic), n = 1 (isothermal),
 * which is the article's compressibility relation G = V/(k·R·T)·dp/dt (eqs. 9-11) plus the
 * boundary work term of a moving piston (eqs. 12-13).
 *
 * Mass. m = p·V/(R·T(p)). With T(p) isentropic, m ∝ V·p^(1/k), so
 *     dm/dt = (p/(R·T))·(dV/dt + V/(k·p)·dp/dt) = G
 * exactly for the dp/dt above (likewise for n = 1 with T constant): pressure and mass are two
 * consistent views of the same state, and ∫G dt = Δm holds to the integrator's accuracy.
 *
 * Assumptions: ideal gas, uniform state in the chamber, no heat exchange (adiabatic) or perfect
 * heat exchange (isothermal), inflowing gas brings no enthalpy other than the one implied by
 * T(p). Precondition V > 0. A non-positive pressure is treated as a tiny positive one so that
 * T(p) stays finite; NaN propagates.
 */
#include <math.h>

#include "pneudrive/gas.h"

/** [Pa] floor for pressures, far below any physical state of the drive. */
#define PNEU_P_FLOOR_ PNEU_GAS_P_FLOOR /* pneudrive/gas.h */

double pneu_gas_temperature(const pneu_gas *gas, double p) {
  if (gas->thermal == PNEU_THERMAL_ISOTHERMAL) return gas->T_supply;
  if (p < PNEU_P_FLOOR_) p = PNEU_P_FLOOR_;
  return gas->T_supply * pow(p / gas->p_supply, (gas->k - 1.0) / gas->k);
}

double pneu_gas_temperature_dp_T(const pneu_gas *gas, double p, double T) {
  if (gas->thermal == PNEU_THERMAL_ISOTHERMAL || p < PNEU_P_FLOOR_) return 0.0;
  return (gas->k - 1.0) / gas->k * T / p;
}

double pneu_gas_temperature_dp(const pneu_gas *gas, double p) {
  return pneu_gas_temperature_dp_T(gas, p, pneu_gas_temperature(gas, p));
}

double pneu_chamber_dpdt_T(const pneu_gas *gas, double p, double T, double V, double dVdt,
                           double G) {
  const double n = gas->thermal == PNEU_THERMAL_ISOTHERMAL ? 1.0 : gas->k;
  return n * (gas->R * T * G - p * dVdt) / V;
}

double pneu_chamber_dpdt(const pneu_gas *gas, double p, double V, double dVdt, double G) {
  return pneu_chamber_dpdt_T(gas, p, pneu_gas_temperature(gas, p), V, dVdt, G);
}

double pneu_chamber_mass(const pneu_gas *gas, double p, double V) {
  return p * V / (gas->R * pneu_gas_temperature(gas, p));
}

void pneu_chamber_energy(const pneu_gas *gas, double p, double T, double V, double dVdt,
                         double G, double H, double *dpdt, double *dTdt) {
  const double k = gas->k, R = gas->R;
  const double dp = (k * R * H - k * p * dVdt) / V;
  *dpdt = dp;
  *dTdt = T * (dp / p + dVdt / V - R * T * G / (p * V));
}
