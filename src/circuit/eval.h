/*
 * What the right-hand side, the indicators and the outputs share, computed from (t, y) once
 * (pneu_circuit_eval): node pressures and temperatures, edge flows and the openings they used,
 * the bodies' forces; and a flow's gradient for the Jacobian.
 */
#ifndef PNEU_CIRCUIT_EVAL_H
#define PNEU_CIRCUIT_EVAL_H

#include "circuit/layout.h"
#include "circuit/netlist.h"
#include "pneudrive/gas.h"

/** An opening u of a restriction (0 shut, 1 nominal) and its gradient: u depends on at most two
 * states, y[j[0]] and y[j[1]] (j = -1: none), with ∂u/∂y_j[k] = d[k]. */
typedef struct pneu_opening {
  double u;
  int j[2];
  double d[2];
} pneu_opening;

/** Everything computed from (t, y) once, shared by derivatives, roots and outputs. Gas values
 * are indexed by the node and edge ids of the circuit's network (netlist.h). */
typedef struct pneu_eval {
  double p[PNEU_NET_MAX_NODES];   /* [Pa] node pressures */
  double T[PNEU_NET_MAX_NODES];   /* [K] node temperatures */
  double sig[PNEU_NET_MAX_NODES]; /* temperature-drop factors σ (-1: unknown, isothermal) */
  double W[PNEU_NET_MAX_NODES];   /* [m³] chamber volumes */
  double dW[PNEU_NET_MAX_NODES];  /* [m³/s] their rates */
  double net[PNEU_NET_MAX_NODES]; /* [kg/s] net mass inflow of each chamber */
  double H[PNEU_NET_MAX_NODES];   /* [kg·K/s] net enthalpy inflow / c_p (energy balance only) */
  double G[PNEU_NET_MAX_EDGES];   /* [kg/s] edge flows, a -> b */
  pneu_opening o[PNEU_NET_MAX_EDGES]; /* the openings the flows used, with their gradients */
  double F_body[PNEU_MAX_BODIES]; /* [N] the bodies' forces without friction */
  double F_brake[PNEU_MAX_BRAKES];  /* [N] each brake's friction force magnitude α·F_т */
  double F_piston[PNEU_MAX_BRAKES]; /* [N] its piston's force without friction (spring) */
  double F_spool[PNEU_MAX_SPOOLS]; /* [N] spool forces without friction */
} pneu_eval;

/** ∂G/∂y of a flow G from port a to port b with partials f at opening o, into the net-inflow
 * gradients ga (-G) and gb (+G); either NULL for a reservoir (jacobian.c). */
void pneu_edge_add_flow_grad(double *ga, double *gb, const pneu_flow_d *f, const pneu_opening *o,
                             pneu_jport a, pneu_jport b);

#endif
