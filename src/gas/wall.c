/*
 * Heat exchange of a chamber's gas with its walls (include/pneudrive/gas.h), the energy model
 * (gas.thermal = energy) with gas.h_wall > 0. Newton's law of cooling with the walls at the
 * ambient temperature T_w (= T_м: the atmosphere and the supply are at T_м, docs/model.md):
 *     Q = h·A_w·(T_w - T)                                        [W into the gas]
 * and the chamber's first law with c_p·H the enthalpy inflow, U = p·V/(k - 1):
 *     dU/dt = c_p·H - p·dV/dt + Q
 *  => dp/dt = (k·R·H - k·p·dV/dt + (k - 1)·Q)/V                     (c_p = k·R/(k - 1))
 *     dT/dt = T·(dp/dt/p + (dV/dt)/V - R·T·G/(p·V))                  (from m = p·V/(R·T))
 * h = 0 gives the adiabatic walls of pneu_chamber_energy exactly; h -> infinity holds T at T_w,
 * the isothermal model (tests/test_line.c, both limits). The wetted areas A_w are the
 * circuit's (src/circuit/line.c, pneu_net_wall_area).
 */
#include "pneudrive/gas.h"

void pneu_chamber_energy_wall(const pneu_gas *gas, double p, double T, double V, double dVdt,
                              double G, double H, double Q, double *dpdt, double *dTdt) {
  const double k = gas->k, R = gas->R;
  const double dp = (k * R * H - k * p * dVdt + (k - 1.0) * Q) / V;
  *dpdt = dp;
  *dTdt = T * (dp / p + dVdt / V - R * T * G / (p * V));
}
