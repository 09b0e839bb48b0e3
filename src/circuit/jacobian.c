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

/* A port of a restriction: a state pressure (index, T, dT/dp) or a fixed reservoir (index -1). */
typedef struct port {
  int i;
  double p, T, dT;
} port;

/* ∂G/∂y_i = d of a flow G out of chamber a into chamber b: into their net-inflow gradients ga
 * (-d) and gb (+d), either NULL for a reservoir; i < 0: no state. */
static void add_grad(double *ga, double *gb, int i, double d) {
  if (i < 0) return;
  if (ga) ga[i] -= d;
  if (gb) gb[i] += d;
}

/* The flow G from port a to port b through r at opening o, evaluated once for both chambers. */
static void add_flow(double *ga, double *gb, const pneu_restriction *r, const pneu_gas *gas,
                     const pneu_opening *o, port a, port b) {
  const pneu_flow_d f = pneu_flow_partials(r, gas, o->u, a.p, a.T, b.p, b.T);
  add_grad(ga, gb, a.i, f.dpa + f.dTa * a.dT);
  add_grad(ga, gb, b.i, f.dpb + f.dTb * b.dT);
  for (int k = 0; k < 2; ++k) add_grad(ga, gb, o->j[k], f.du * o->d[k]);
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
  const pneu_valve_params *vp = &p->valve;
  const int n = L->n;
  memset(J, 0, (size_t)n * (size_t)n * sizeof *J);
  pneu_eval e;
  pneu_circuit_eval(c, y, &e);

  const double v = y[L->v];
  const double pa = gas->p_atm, pm = gas->p_supply, Ta = gas->T_supply;
  const port atm = {-1, pa, Ta, 0.0}, sup = {-1, pm, Ta, 0.0};
  const port P1 = {L->p1, y[L->p1], e.T1, pneu_gas_temperature_dp_T(gas, y[L->p1], e.T1)};
  const port P2 = {L->p2, y[L->p2], e.T2, pneu_gas_temperature_dp_T(gas, y[L->p2], e.T2)};
  const port P3 = {L->p3, y[L->p3], e.T3, pneu_gas_temperature_dp_T(gas, y[L->p3], e.T3)};
  const port P4 = {L->p4, y[L->p4], e.T4, pneu_gas_temperature_dp_T(gas, y[L->p4], e.T4)};
  const port P5 = {L->p5, y[L->p5], e.T5, pneu_gas_temperature_dp_T(gas, y[L->p5], e.T5)};

  /* net inflows of the chambers and their gradients */
  double g1[PNEU_MAX_STATES] = {0}, g2[PNEU_MAX_STATES] = {0}, g3[PNEU_MAX_STATES] = {0};
  double g4[PNEU_MAX_STATES] = {0}, g5[PNEU_MAX_STATES] = {0}, gy[PNEU_MAX_STATES] = {0};
  add_flow(NULL, g1, &vp->supply, gas, &e.o.sup, sup, P1);       /* G1 */
  add_flow(g1, g3, &vp->feed1, gas, &e.o.f1, P1, P3);             /* Gf1 */
  add_flow(g1, g4, &vp->feed2, gas, &e.o.f2, P1, P4);             /* Gf2 */
  add_flow(g3, NULL, &vp->nozzle1, gas, &e.o.n1, P3, atm);        /* Gn1 */
  add_flow(g4, NULL, &vp->nozzle2, gas, &e.o.n2, P4, atm);        /* Gn2 */
  add_flow(g2, NULL, &vp->drain_fast, gas, &e.o.df, P2, atm);     /* G2 */
  add_flow(g2, NULL, &vp->drain_slow, gas, &e.o.ds, P2, atm);
  add_flow(NULL, g5, &vp->brake_fill, gas, &e.o.bfill, sup, P5);  /* Gb */
  add_flow(g5, NULL, &vp->brake_vent, gas, &e.o.bvent, P5, atm);

  const double S = c->S;
  /* chamber 1: W1 = S (x + x01), V̇ = S v */
  {
    double *row = J + (size_t)L->p1 * (size_t)n;
    const double Gn = e.G1 - e.Gf1 - e.Gf2, p1 = P1.p;
    chamber_row(row, gas, n, L->p1, e.T1, P1.dT, e.W1, S * v, Gn, g1);
    const double dp = pneu_chamber_dpdt_T(gas, p1, e.T1, e.W1, S * v, Gn);
    const double nk = gas->thermal == PNEU_THERMAL_ISOTHERMAL ? 1.0 : gas->k;
    row[L->x] += -dp / e.W1 * S;
    row[L->v] += -nk * p1 * S / e.W1;
  }
  /* chamber 2: W2 = S (L - x + x02), V̇ = -S v */
  {
    double *row = J + (size_t)L->p2 * (size_t)n;
    const double p2 = P2.p;
    chamber_row(row, gas, n, L->p2, e.T2, P2.dT, e.W2, -S * v, -e.G2, g2);
    const double dp = pneu_chamber_dpdt_T(gas, p2, e.T2, e.W2, -S * v, -e.G2);
    const double nk = gas->thermal == PNEU_THERMAL_ISOTHERMAL ? 1.0 : gas->k;
    row[L->x] += dp / e.W2 * S;
    row[L->v] += nk * p2 * S / e.W2;
  }
  chamber_row(J + (size_t)L->p3 * (size_t)n, gas, n, L->p3, e.T3, P3.dT, c->W3, 0.0,
              e.Gf1 - e.Gn1, g3);
  chamber_row(J + (size_t)L->p4 * (size_t)n, gas, n, L->p4, e.T4, P4.dT, c->W4, 0.0,
              e.Gf2 - e.Gn2, g4);
  /* control channel: W5 = volume (+ 2 S_т x_т), V̇5 = 2 S_т v_т (spring-applied brake) */
  {
    double *row = J + (size_t)L->p5 * (size_t)n;
    chamber_row(row, gas, n, L->p5, e.T5, P5.dT, e.W5, e.dW5, e.Gb, g5);
    if (L->xt >= 0) {
      const double dp = pneu_chamber_dpdt_T(gas, P5.p, e.T5, e.W5, e.dW5, e.Gb);
      const double nk = gas->thermal == PNEU_THERMAL_ISOTHERMAL ? 1.0 : gas->k;
      row[L->xt] += -dp / e.W5 * 2.0 * c->St;
      row[L->vt] += -nk * P5.p * 2.0 * c->St / e.W5;
    }
  }
  /* pilot channel (circuit level) */
  if (L->py >= 0) {
    const port PY = {L->py, y[L->py], e.Ty, pneu_gas_temperature_dp_T(gas, y[L->py], e.Ty)};
    add_flow(NULL, gy, &vp->pilot, gas, &e.o.yfill, sup, PY);
    add_flow(gy, NULL, &vp->pilot, gas, &e.o.yvent, PY, atm);
    chamber_row(J + (size_t)L->py * (size_t)n, gas, n, L->py, e.Ty, PY.dT,
                p->sensor.pilot_volume, 0.0, e.Gy, gy);
  }

  /* carriage, eq. (1): F = S (P1 - P2) - F_вн + F_stop; extra friction α·F_т */
  {
    double dF[PNEU_MAX_STATES] = {0}, dFb[PNEU_MAX_STATES] = {0};
    const pneu_carriage_params *cp = &p->carriage;
    dF[L->p1] = S;
    dF[L->p2] = -S;
    if (c->m.contact != 0) {
      dF[L->x] = -cp->stop_stiffness;
      dF[L->v] = -cp->stop_damping;
    }
    if (p->brake.type == PNEU_BRAKE_SPRING) {
      if (c->m.piston == PNEU_BODY_AT_LO && e.F_piston < 0.0) { /* F_т = μ·(-F_piston) */
        dFb[L->p5] = -p->brake.mu * c->St;
        dFb[L->xt] = -p->brake.mu * p->brake.spring_rate;
      }
    } else if (c->m.alpha && P5.p - pa > 0.0) { /* F_т = k_т (P5 - p_a) S_т */
      dFb[L->p5] = p->brake.k_t * c->St;
    }
    body_rows(J, n, L->x, L->v, &c->carriage, c->m.carriage, dF, dFb);
  }
  /* brake piston, eq. (3): F_piston = S_т (P5 - p_a) + F_вн.т - c (x_0т - x_т) */
  if (L->xt >= 0) {
    double dF[PNEU_MAX_STATES] = {0};
    dF[L->p5] = c->St;
    dF[L->xt] = p->brake.spring_rate;
    body_rows(J, n, L->xt, L->vt, &c->piston, c->m.piston, dF, NULL);
  }
  /* spools, eqs. (17)-(20): F = drive - preload - c·x_s */
  if (p->control.level == PNEU_LEVEL_CIRCUIT) {
    const pneu_spool_params *sp[4] = {&p->control.spool1, &p->control.spool2,
                                      &p->control.spool3, &p->control.spool4};
    for (int i = 0; i < 4; ++i) {
      double dF[PNEU_MAX_STATES] = {0};
      dF[L->xs[i]] = -sp[i]->spring;
      if (i == 2) dF[L->py] = sp[i]->area;
      if (i == 3) {
        dF[L->p3] = sp[i]->area;
        dF[L->p4] = -sp[i]->area;
      }
      body_rows(J, n, L->xs[i], L->vs[i], &c->spool[i], c->m.spool[i], dF, NULL);
    }
  }
}
