/*
 * Analytic Jacobian of pneu_circuit_rhs (see jacobian.h).
 *
 * The derivatives are those of the equations in circuit.c, chamber.c, flow.c and body.c, written
 * out by hand; tests/test_jacobian.c checks them against central finite differences of
 * pneu_circuit_rhs in every level, brake type, flow law and mode, so a change of the physics that
 * is not carried over here fails that test.
 *
 * The flows and their partials come from the flow law itself (pneu_flow_partials, flow.c), the
 * openings and their gradients from the circuit (pneu_circuit_openings, circuit.c), so only the
 * assembly is here.
 * Chambers (chamber.c): ṗ = n·(R·T(p)·G - p·V̇)/V with T(p) = T_м (p/p_м)^((k-1)/k), so
 *   ∂ṗ/∂p = n·(R·T'(p)·G - V̇)/V + n·R·T/V·∂G/∂p,  ∂ṗ/∂V = -ṗ/V,  ∂ṗ/∂V̇ = -n·p/V.
 */
#include "circuit/jacobian.h"

#include <math.h>
#include <string.h>

#include "mech/body.h"

typedef pneu_jport port;

/* ∂G/∂y_i = d of a flow G out of chamber a into chamber b: into their net-inflow gradients ga
 * (-d) and gb (+d), either NULL for a reservoir; i < 0: no state. */
static void add_grad(double *ga, double *gb, int i, double d) {
  if (i < 0) return;
  if (ga) ga[i] -= d;
  if (gb) gb[i] += d;
}

void pneu_edge_add_flow_grad(double *ga, double *gb, const pneu_flow_d *f, const pneu_opening *o,
                             pneu_jport a, pneu_jport b) {
  add_grad(ga, gb, a.i, f->dpa + f->dTa * a.dT);
  add_grad(ga, gb, b.i, f->dpb + f->dTb * b.dT);
  for (int k = 0; k < 2; ++k) add_grad(ga, gb, o->j[k], f->du * o->d[k]);
}

/* Row of a chamber: ṗ = n·(R·T·G - p·V̇)/V, G = net inflow (value Gnet, gradient gG). */
static void chamber_row(double *row, const pneu_gas *gas, int n_states, int ip, double T, double dT,
                        double V, double dVdt, double Gnet, const double *gG) {
  const double nk = gas->thermal == PNEU_THERMAL_ISOTHERMAL ? 1.0 : gas->k;
  const double a = nk * gas->R * T / V;
  for (int j = 0; j < n_states; ++j) row[j] += a * gG[j];
  row[ip] += nk * (gas->R * dT * Gnet - dVdt) / V;
}

/* Rows of a 1-DOF body (body.c): ẋ = v unless held; m·v̇ = F - k·v ∓ (F_c + F_x) when slipping.
 * dF[j], dFx[j]: gradients of the drive force and of the extra friction. */
/* The first n entries of a force gradient zeroed (the states in use, not PNEU_MAX_STATES). */
static inline void zero(double *a, int n) { memset(a, 0, (size_t)n * sizeof *a); }

static void body_rows(double *J, int n, int ix, int iv, const pneu_body *b, int mode,
                      const double *dF, const double *dFx) {
  if (!pneu_body_is_held(mode)) J[ix * n + iv] = 1.0;
  if (mode != PNEU_BODY_SLIP_POS && mode != PNEU_BODY_SLIP_NEG) return;
  const double s = mode == PNEU_BODY_SLIP_POS ? -1.0 : 1.0; /* sign of the friction term */
  for (int j = 0; j < n; ++j) J[iv * n + j] += (dF[j] + s * (dFx ? dFx[j] : 0.0)) / b->mass;
  J[iv * n + iv] -= b->k_visc / b->mass;
}

void pneu_circuit_jacobian(const pneu_circuit *c, double t, const double *y, double *J) {
  (void)t;
  const pneu_params *p = &c->p;
  const pneu_gas *gas = &p->gas;
  const pneu_layout *L = &c->L;
  const pneu_net *net = &c->net;
  const int n = L->n;
  memset(J, 0, (size_t)n * (size_t)n * sizeof *J);
  pneu_eval e;
  pneu_circuit_eval(c, y, &e);
  const double pa = c->p_amb; /* the atmosphere's (reservoir.c) */
  const double nk = gas->thermal == PNEU_THERMAL_ISOTHERMAL ? 1.0 : gas->k;

  /* ports of the nodes: a chamber's pressure state, or a reservoir (index -1) */
  port P[PNEU_NET_MAX_NODES];
  for (int i = 0; i < net->nnodes; ++i) {
    const pneu_node *nd = &net->node[i];
    if (nd->kind == PNEU_NODE_CHAMBER)
      P[i] = (port){nd->ch.ip, e.p[i], e.T[i], pneu_gas_temperature_dp_T(gas, e.p[i], e.T[i])};
    else
      P[i] = (port){-1, e.p[i], e.T[i], 0.0};
  }
  /* net inflows of the chambers and their gradients, from the one edge table */
  double g[PNEU_NET_MAX_NODES][PNEU_MAX_STATES];
  for (int i = 0; i < net->nnodes; ++i) /* the rows in use, the n states of each */
    memset(g[i], 0, (size_t)n * sizeof g[i][0]);
  for (int k = 0; k < net->nedges; ++k) {
    const pneu_edge *ed = &net->edge[k];
    double *ga = net->node[ed->a].kind == PNEU_NODE_CHAMBER ? g[ed->a] : NULL;
    double *gb = net->node[ed->b].kind == PNEU_NODE_CHAMBER ? g[ed->b] : NULL;
    ed->ops->grad(c, ed, k, &e, P[ed->a], P[ed->b], ga, gb);
  }
  /* chamber rows; a moving wall adds ∂ṗ/∂W·∂W/∂x and ∂ṗ/∂V̇·∂V̇/∂v (eqs. 12-13, 16) */
  for (int i = 0; i < net->nnodes; ++i) {
    const pneu_node *nd = &net->node[i];
    if (nd->kind != PNEU_NODE_CHAMBER) continue;
    double *row = J + (size_t)nd->ch.ip * (size_t)n;
    chamber_row(row, gas, n, nd->ch.ip, e.T[i], P[i].dT, e.W[i], e.dW[i], e.net[i], g[i]);
    if (nd->ch.law != PNEU_VOL_FIXED) {
      const double dWdx = pneu_net_dW_dx(&nd->ch);
      const double dp = pneu_chamber_dpdt_T(gas, e.p[i], e.T[i], e.W[i], e.dW[i], e.net[i]);
      row[nd->ch.ix] += -dp / e.W[i] * dWdx;
      row[nd->ch.iv] += -nk * e.p[i] * dWdx / e.W[i];
    }
  }
  pneu_line_jacobian(c, y, &e, J, n); /* the lines' faces (line.c) */
  /* the bodies, eq. (1) each: F = S (p_a - p_b) - F_вн + F_stop, with the friction α·F_т of
   * the brakes whose pads hold it */
  for (int k = 0; k < c->nbodies; ++k) {
    const pneu_cbody *b = &c->body[k];
    const pneu_carriage_params *bq = pneu_circuit_bodyp(c, k);
    double dF[PNEU_MAX_STATES], dFb[PNEU_MAX_STATES];
    zero(dF, n);
    dF[b->face_ip[0]] += b->S; /* its faces: P1 and P2 in the reference netlists */
    dF[b->face_ip[1]] -= b->Sb;
    if (c->m.contact[k] != 0) {
      dF[b->ix] = -bq->stop_stiffness;
      dF[b->iv] = -bq->stop_damping;
    }
    int held = 0;
    for (int j = 0; j < c->nbrakes; ++j) {
      const pneu_cbrake *br = &c->brake[j];
      if (br->body != k) continue;
      if (!held++) zero(dFb, n);
      const pneu_brake_params *bp = pneu_circuit_brakep(c, j);
      const int ib = br->ip; /* its chamber (P5 in the reference netlists) */
      if (bp->type == PNEU_BRAKE_SPRING) {
        if (c->m.piston[j] == PNEU_BODY_AT_LO && e.F_piston[j] < 0.0) { /* F_т = μ·(-F_piston) */
          dFb[ib] += -bp->mu * br->St;
          dFb[br->ix] += -bp->mu * bp->spring_rate;
        }
      } else if (c->m.alpha[j] && y[ib] - pa > 0.0) { /* F_т = k_т (P5 - p_a) S_т */
        dFb[ib] += bp->k_t * br->St;
      }
    }
    body_rows(J, n, b->ix, b->iv, &b->body, c->m.body[k], dF, held ? dFb : NULL);
  }
  /* the brake pistons, eq. (3): F_piston = S_т (P5 - p_a) + F_вн.т - c (x_0т - x_т) */
  for (int j = 0; j < c->nbrakes; ++j) {
    const pneu_cbrake *br = &c->brake[j];
    if (br->ix < 0) continue;
    double dF[PNEU_MAX_STATES];
    zero(dF, n);
    dF[br->ip] = br->St;
    dF[br->ix] = pneu_circuit_brakep(c, j)->spring_rate;
    body_rows(J, n, br->ix, br->iv, &br->piston, c->m.piston[j], dF, NULL);
  }
  /* spools, eqs. (17)-(20): F = drive - preload - c·x_s, a pressure drive area·(p+ - p-) */
  for (int i = 0; i < c->nspools; ++i) {
    const pneu_spool_params *sp = (const pneu_spool_params *)(const void *)(
        (const char *)p + c->spool_def[i].params_off);
    double dF[PNEU_MAX_STATES];
    zero(dF, n);
    dF[L->xs[i]] = -sp->spring;
    if (c->spool_def[i].drive == PNEU_SPOOL_PRESSURE)
      for (int f = 0; f < 2; ++f) {
        const pneu_node *nd = &net->node[c->spool_face[i][f]];
        if (nd->kind == PNEU_NODE_CHAMBER) dF[nd->ch.ip] += f ? -sp->area : sp->area;
      }
    body_rows(J, n, L->xs[i], L->vs[i], &c->spool[i], c->m.spool[i], dF, NULL);
  }
  pneu_valve_timing_jacobian(c, J, n); /* the on/off valves' lag */
  pneu_dirvalve_jacobian(c, J, n);     /* the directional valves' */
}
