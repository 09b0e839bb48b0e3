/*
 * Analytic Jacobian of the drive's derivatives (pneu_circuit_rhs), for the implicit solver.
 * Pure functions; no SUNDIALS types (the glue is in src/solve/sim.c).
 */
#ifndef PNEU_CIRCUIT_JACOBIAN_H
#define PNEU_CIRCUIT_JACOBIAN_H

#include "circuit/circuit.h"
#include "pneudrive/gas.h"

/**
 * J[i·n + j] = ∂ẏ_i/∂y_j of pneu_circuit_rhs at (t, y) with the circuit's modes held fixed,
 * n = c->L.n, row-major. The modes' switching surfaces are events, not part of the Jacobian; at a
 * kink inside a mode (table breakpoints, laminar or choke ratio) the derivative of the branch the
 * derivatives evaluate is returned.
 */
void pneu_circuit_jacobian(const pneu_circuit *c, double t, const double *y, double *J);

#endif
