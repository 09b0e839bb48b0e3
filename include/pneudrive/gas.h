/**
 * @file gas.h
 * Gas properties, restriction flow laws and variable-volume chambers (article eqs. 9-16).
 *
 * All quantities SI, pressures absolute [Pa], temperatures [K], mass flows [kg/s].
 * Functions are pure: no allocation, no I/O, no globals.
 */
#ifndef PNEUDRIVE_GAS_H
#define PNEUDRIVE_GAS_H

#include "pneudrive/export.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Thermal model of a chamber. */
typedef enum pneu_thermal {
  PNEU_THERMAL_ADIABATIC = 0, /**< article: T = T_м (p/p_м)^((k-1)/k), dp/dt with factor k */
  PNEU_THERMAL_ISOTHERMAL = 1, /**< T = T_м, dp/dt without factor k */
  PNEU_THERMAL_ENERGY = 2      /**< T a state per chamber: mass and energy balance */
} pneu_thermal;

/** The working gas and its reference (supply) state. */
typedef struct pneu_gas {
  double R;         /**< [J/(kg·K)] gas constant R, (0, 1e4], article 287 */
  double k;         /**< [-] adiabatic exponent k, (1, 1.67], article 1.4 */
  double T_supply;  /**< [K] supply temperature T_м, (200, 400], article 293 */
  double p_supply;  /**< [Pa abs] supply pressure p_м, article 6e5 (listing misprint 6e-5) */
  double p_atm;     /**< [Pa abs] atmosphere p_a, article 1.01325e5 */
  pneu_thermal thermal; /**< chamber thermal model */
  int temp_factor;      /**< quadratic law: 0 with the article's (pd/pu)^((k-1)/(2k)), 1 without */
  double h_wall;        /**< [W/(m²·K)] wall heat transfer coefficient h (energy model; 0:
                             adiabatic walls), the walls at T_м */
} pneu_gas;

/** Flow law of a restriction. */
typedef enum pneu_flow_law {
  PNEU_FLOW_QUADRATIC = 0, /**< article: G = f·sqrt((pu²-pd²)/(ξ·R·Tu))·(pd/pu)^((k-1)/(2k)) */
  PNEU_FLOW_ISO6358 = 1,   /**< ISO 6358: sonic conductance C, critical ratio b */
  PNEU_FLOW_NOZZLE = 2     /**< Saint-Venant–Wantzel isentropic nozzle with discharge coeff. */
} pneu_flow_law;

/**
 * A fixed restriction: nominal geometry and flow-law coefficients. A variable restriction
 * (valve port, jet nozzle) is the same restriction at an opening u in [0, 1] of its nominal size.
 */
typedef struct pneu_restriction {
  pneu_flow_law law; /**< which law */
  double d;          /**< [m] nominal diameter (area f = π d²/4), quadratic and nozzle laws */
  double xi;         /**< [-] resistance coefficient ξ, quadratic law */
  double C;          /**< [m³/(s·Pa)] sonic conductance at full opening, ISO 6358 */
  double b;          /**< [-] critical pressure ratio, ISO 6358, [0, 1) */
  double cd;         /**< [-] discharge coefficient, nozzle law, (0, 1] */
  double r_lam;      /**< [-] pressure ratio above which the flow is linearised (laminar zone) */
  double qn;         /**< [m³/s ANR] datasheet standard nominal flow q_nN (6 -> 5 bar gauge);
                          if > 0 it sets C of the ISO 6358 law (pneu_iso_conductance) */
} pneu_restriction;

/**
 * ISO 6358 sonic conductance C [m³/(s·Pa)] of a valve from its datasheet standard nominal flow
 * q_nN [m³/s, ANR] (VDI 3290 / ISO 6358: upstream 6 bar gauge, downstream 5 bar gauge, taken as
 * 7.01325 and 6.01325 bar absolute, at T0) and critical ratio b:
 *   q_nN = C·p1·sqrt(1 - ((p2/p1 - b)/(1 - b))²)   (subsonic at 6 -> 5 bar for b < 0.857).
 */
PNEU_API double pneu_iso_conductance(double qn, double b);

/** π, the one definition (areas of bores and diameters). */
#define PNEU_PI 3.14159265358979323846

/** [kg/m³] density of air at ANR (ISO 8778 / ISO 6358 reference: 20 °C, 100 kPa), for litres
 * ANR ("normal litres"). */
#define PNEU_RHO_ANR 1.185

/** Nominal flow area π d²/4 [m²]. */
PNEU_API double pneu_area_of_diameter(double d);

/**
 * Mass flow from port a to port b [kg/s], positive when p_a > p_b, through restriction r opened
 * to u (0 closed, 1 nominal). Upstream temperature is taken from the upstream port.
 * Continuous and with finite slope at p_a = p_b (laminar zone), antisymmetric under port swap,
 * exactly zero for u <= 0.
 */
PNEU_API double pneu_flow(const pneu_restriction *r, const pneu_gas *gas, double u,
                          double p_a, double T_a, double p_b, double T_b);

/**
 * pneu_flow with the temperature-drop factors σ_a = (p_a/p_м)^((k-1)/(2k)), σ_b likewise, already
 * known (σ = sqrt(T/T_м) for an adiabatic chamber): the quadratic law's (pd/pu)^((k-1)/(2k)) is
 * then σ_d/σ_u instead of a pow() per flow. A σ <= 0 means unknown (pow() is used). Other laws
 * and the laminar zone ignore them. Equal to pneu_flow up to rounding.
 */
PNEU_API double pneu_flow_sigma(const pneu_restriction *r, const pneu_gas *gas, double u,
                                double p_a, double T_a, double s_a, double p_b, double T_b,
                                double s_b);

/** A mass flow and its partial derivatives (see pneu_flow_partials). */
typedef struct pneu_flow_d {
  double G;   /**< [kg/s] pneu_flow(r, gas, u, p_a, T_a, p_b, T_b) */
  double dpa; /**< ∂G/∂p_a at constant T_a */
  double dpb; /**< ∂G/∂p_b at constant T_b */
  double dTa; /**< ∂G/∂T_a */
  double dTb; /**< ∂G/∂T_b */
  double du;  /**< ∂G/∂u (0 for u <= 0: the restriction is shut) */
} pneu_flow_d;

/**
 * pneu_flow and its partial derivatives, for every flow law, laminar zone and direction (the
 * same code as pneu_flow, so value and gradient cannot drift apart). Where the law has a kink
 * (laminar ratio, choke ratio, ISO critical ratio, Δp = 0) the derivative of the branch the flow
 * takes is returned.
 */
PNEU_API pneu_flow_d pneu_flow_partials(const pneu_restriction *r, const pneu_gas *gas, double u,
                                        double p_a, double T_a, double p_b, double T_b);

/** [Pa] floor of the pressures the gas laws take (a lower pressure is taken as this). */
#define PNEU_GAS_P_FLOOR 1e-6

/** Chamber gas temperature at pressure p [K]: adiabatic relation (article) or T_supply. */
PNEU_API double pneu_gas_temperature(const pneu_gas *gas, double p);

/** dT/dp of pneu_gas_temperature [K/Pa] (0 when isothermal). */
PNEU_API double pneu_gas_temperature_dp(const pneu_gas *gas, double p);

/** pneu_gas_temperature_dp with T = pneu_gas_temperature(gas, p) already known. */
double pneu_gas_temperature_dp_T(const pneu_gas *gas, double p, double T);

/**
 * Pressure derivative of a chamber of volume V [m³] changing at dVdt [m³/s] with net mass
 * inflow G [kg/s] (article eqs. 10-13): dp/dt = n·R·T·G/V - n·p·(dV/dt)/V with n = k
 * (adiabatic) or 1 (isothermal), T = pneu_gas_temperature(p).
 */
PNEU_API double pneu_chamber_dpdt(const pneu_gas *gas, double p, double V, double dVdt, double G);

/** pneu_chamber_dpdt with T = pneu_gas_temperature(gas, p) already known (saves its pow()). */
double pneu_chamber_dpdt_T(const pneu_gas *gas, double p, double T, double V, double dVdt,
                           double G);

/** Gas mass in a chamber [kg]: p·V/(R·T(p)). Consistent with pneu_chamber_dpdt. */
PNEU_API double pneu_chamber_mass(const pneu_gas *gas, double p, double V);

/**
 * Energy balance of a chamber with adiabatic walls, the gas temperature T a state of its own
 * (gas.thermal = energy; beyond the article, which ties T to p): with G the net mass inflow and
 * H = Σ G_j·T_j the net inflow of enthalpy divided by c_p (each flow at its upstream
 * temperature; outflows at T),
 *   dp/dt = (k·R·H - k·p·dV/dt) / V
 *   dT/dt = T·(dp/dt / p + (dV/dt) / V - R·T·G / (p·V))        (from m = pV/(RT))
 * so that dm/dt = G and dU/dt = c_p·H - p·dV/dt with U = p·V/(k - 1).
 */
PNEU_API void pneu_chamber_energy(const pneu_gas *gas, double p, double T, double V, double dVdt,
                                  double G, double H, double *dpdt, double *dTdt);

/**
 * pneu_chamber_energy with heat exchange through the walls (gas.h_wall > 0): Q = h·A·(T_w - T)
 * [W] into the gas, so dU/dt = c_p·H - p·dV/dt + Q and
 *   dp/dt = (k·R·H - k·p·dV/dt + (k - 1)·Q) / V,   dT/dt as in pneu_chamber_energy.
 * Q = 0 gives exactly pneu_chamber_energy (src/gas/wall.c).
 */
PNEU_API void pneu_chamber_energy_wall(const pneu_gas *gas, double p, double T, double V,
                                       double dVdt, double G, double H, double Q, double *dpdt,
                                       double *dTdt);

/**
 * Darcy friction factor f of a round pipe at Reynolds number Re >= 0 and relative roughness
 * rr = ε/d >= 0, by Churchill's (1977) correlation, one smooth expression over the laminar,
 * transitional and turbulent regimes:
 *   f = 8·[(8/Re)^12 + (A + B)^(-3/2)]^(1/12),
 *   A = [2.457·ln(1/((7/Re)^0.9 + 0.27·rr))]^16,   B = (37530/Re)^16;
 * f = 64/Re (Hagen-Poiseuille) in laminar flow, Colebrook-White's f in turbulent flow
 * (src/gas/pipe.c). Returns +inf at Re = 0.
 */
PNEU_API double pneu_pipe_friction(double Re, double rr);

/** f·Re/64 of pneu_pipe_friction: 1 in laminar flow (finite at Re = 0, where it is 1), the
 * factor by which friction exceeds Hagen-Poiseuille's. */
PNEU_API double pneu_pipe_friction_ratio(double Re, double rr);

/** Enthalpy flow / c_p [kg·K/s] carried by a mass flow G from a (T_a) to b (T_b): G times the
 * upstream temperature. */
static inline double pneu_enthalpy_flow(double G, double T_a, double T_b) {
  return G * (G >= 0.0 ? T_a : T_b);
}

#ifdef __cplusplus
}
#endif
#endif
