/*
 * Analytic Jacobian of the drive's derivatives (pneu_circuit_rhs), for the implicit solver.
 * Pure functions; no SUNDIALS types (the glue is in src/solve/sim.c).
 */
#ifndef PNEU_CIRCUIT_JACOBIAN_H
#define PNEU_CIRCUIT_JACOBIAN_H

#include "circuit/circuit.h"
#include "pneudrive/gas.h"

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
 * pneu_flow and its partial derivatives, for every flow law, laminar zone and direction. Where
 * the law has a kink (laminar ratio, choke ratio, ISO critical ratio, Δp = 0) the derivative of
 * the branch the flow function takes is returned.
 */
pneu_flow_d pneu_flow_partials(const pneu_restriction *r, const pneu_gas *gas, double u,
                               double p_a, double T_a, double p_b, double T_b);

/** dT/dp of pneu_gas_temperature. */
double pneu_gas_temperature_dp(const pneu_gas *gas, double p);

/**
 * J[i·n + j] = ∂ẏ_i/∂y_j of pneu_circuit_rhs at (t, y) with the circuit's modes held fixed,
 * n = c->L.n, row-major. The modes' switching surfaces are events, not part of the Jacobian; at a
 * kink inside a mode (table breakpoints, laminar or choke ratio) the derivative of the branch the
 * derivatives evaluate is returned.
 */
void pneu_circuit_jacobian(const pneu_circuit *c, double t, const double *y, double *J);

#endif
