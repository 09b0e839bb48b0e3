/*
 * The air of a full machine cycle beyond the simulated forward stroke and dwell: the return
 * stroke and the exhaust back to the start state (issue 25, item 1).
 *
 * The simulation ends at the end of the dwell. The drive is double-acting: Fig. 2 of the article
 * has a throttle with check valve on each chamber (ДР1, ДР2: meter-out in both directions), so
 * the carriage returns pneumatically, by the main distributor Р2 in its other position: chamber 2
 * supplied from P_м, chamber 1 (and the brake channel, the sensor's lines) exhausted. Accounted,
 * not simulated (the on/off Р2 of the article's netlist has no return ports):
 *   - the return ends at rest at x_init with the supply still open, so chamber 2 ends full at
 *     the supply pressure and temperature, m_full = p_м·W2(x_init)/(R·T_м) (the adiabatic
 *     relation gives T_м at p_м; the energy balance's gas settles at the walls' T_м);
 *   - the return's supply air is m_full less what chamber 2 held at the end of the dwell (its
 *     air is kept: Р2 connects it to the supply), none if it held more;
 *   - everything then goes out to the atmosphere until every chamber is back at its start
 *     content, so the full cycle's exhaust is the forward exhaust plus the content at the end
 *     plus the return's air less the content at the start.
 * The air drawn per cycle is then air_kg + return_air_kg, the exhaust exhaust_kg + gas_kg[1] +
 * return_air_kg - gas_kg[0]: conserved exactly as the forward balance is.
 */
#include <string.h>

#include "circuit/circuit.h"

double pneu_circuit_chamber_mass(const pneu_circuit *c, const double *y, int node) {
  if (node < 0 || c->net.node[node].kind != PNEU_NODE_CHAMBER) return 0.0;
  pneu_eval e;
  pneu_circuit_eval(c, y, &e);
  return e.p[node] * e.W[node] / (c->p.gas.R * e.T[node]);
}

double pneu_circuit_return_air(const pneu_circuit *c, const double *y) {
  const int i = c->node_p2;
  if (i < 0 || c->net.node[i].kind != PNEU_NODE_CHAMBER) return 0.0;
  double yr[PNEU_MAX_STATES], W, dW;
  memcpy(yr, y, (size_t)c->L.n * sizeof *yr);
  yr[pneu_circuit_cx(c)] = pneu_circuit_bodyp(c, c->ctl)->x_init; /* chamber 2's body's */
  pneu_net_volume(&c->net.node[i].ch, yr, &W, &dW);
  const pneu_gas *g = &c->p.gas;
  const double full = g->p_supply * W / (g->R * g->T_supply);
  const double held = pneu_circuit_chamber_mass(c, y, i);
  return full > held ? full - held : 0.0;
}
