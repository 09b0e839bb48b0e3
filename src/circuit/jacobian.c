/*
 * Analytic Jacobian of pneu_circuit_rhs (see jacobian.h).
 *
 * The derivatives are those of the equations in circuit.c, chamber.c, flow.c and body.c, written
 * out by hand; tests/test_jacobian.c checks them against central finite differences of
 * pneu_circuit_rhs in every level, brake type, flow law and mode, so a change of the physics that
 * is not carried over here fails that test.
 *
 * Flow laws (flow.c) all have the form G = u·B(Tu)·pu·φ(r), r = pd/pu, B ∝ Tu^(-1/2):
 *   ∂G/∂pu = u·B·(φ - r·φ'),  ∂G/∂pd = u·B·φ',  ∂G/∂Tu = -G/(2 Tu),  ∂G/∂u = G/u,
 *   quadratic  φ = sqrt(1 - r²)·r^β (β = (k-1)/(2k), or β = 0 without the temperature factor)
 *              φ' = φ·(β/r - r/(1 - r²))
 *   ISO 6358   φ = ψ(r) = sqrt(1 - s²), s = (r - b)/(1 - b) for r > b, else 1;
 *              φ' = -s/((1 - b)·sqrt(1 - s²))
 *   nozzle     φ = sqrt(g), g = r^(2/k) - r^((k+1)/k) for r > r*, else g(r*); φ' = g'/(2φ)
 * and in the laminar zone r > r_lam, G = u·B(Te)·φ(r_lam)·(pu - pd)/(1 - r_lam) with the
 * temperature Te = w·Tu + (1 - w)·(Tu + Td)/2, w = (1 - r)/(1 - r_lam) (see flow.c).
 * Chambers (chamber.c): ṗ = n·(R·T(p)·G - p·V̇)/V with T(p) = T_м (p/p_м)^((k-1)/k), so
 *   ∂ṗ/∂p = n·(R·T'(p)·G - V̇)/V + n·R·T/V·∂G/∂p,  ∂ṗ/∂V = -ṗ/V,  ∂ṗ/∂V̇ = -n·p/V.
 */
#include "circuit/jacobian.h"

#include <math.h>
#include <string.h>

#include "mech/body.h"

#define ISO_RHO0_ 1.185    /* as flow.c */
#define ISO_T0_ 293.15     /* as flow.c */
#define R_LAM_DEFAULT_ 0.999 /* as flow.c */
#define P_FLOOR_ 1e-6      /* as flow.c and chamber.c */
#define T_FLOOR_ 1e-6      /* as flow.c */

/* dT/dp at p given T = pneu_gas_temperature(gas, p). */
static double temperature_dp(const pneu_gas *gas, double p, double T) {
  if (gas->thermal == PNEU_THERMAL_ISOTHERMAL || p < P_FLOOR_) return 0.0;
  return (gas->k - 1.0) / gas->k * T / p;
}

double pneu_gas_temperature_dp(const pneu_gas *gas, double p) {
  return temperature_dp(gas, p, pneu_gas_temperature(gas, p));
}

/* u·B(Tu) (the flow per unit pu·φ), φ(r) and φ'(r) of a law at ratio r in (0, 1). */
static void law_parts(const pneu_restriction *r, const pneu_gas *gas, double u, double Tu,
                      double ratio, double *uB, double *phi, double *dphi) {
  const double k = gas->k;
  switch (r->law) {
  case PNEU_FLOW_QUADRATIC: {
    const double f = u * pneu_area_of_diameter(r->d);
    const double beta = gas->temp_factor == 0 ? (k - 1.0) / (2.0 * k) : 0.0;
    const double one_m_r2 = 1.0 - ratio * ratio;
    *uB = f / sqrt(r->xi * gas->R * Tu);
    *phi = sqrt(one_m_r2) * (beta != 0.0 ? pow(ratio, beta) : 1.0);
    *dphi = *phi * (beta / ratio - ratio / one_m_r2);
    return;
  }
  case PNEU_FLOW_ISO6358: {
    *uB = u * r->C * ISO_RHO0_ * sqrt(ISO_T0_ / Tu);
    *phi = 1.0;
    *dphi = 0.0;
    if (ratio > r->b) {
      const double s = (ratio - r->b) / (1.0 - r->b);
      const double q = 1.0 - s * s;
      *phi = q > 0.0 ? sqrt(q) : 0.0;
      *dphi = q > 0.0 ? -s / ((1.0 - r->b) * *phi) : 0.0;
    }
    return;
  }
  case PNEU_FLOW_NOZZLE: {
    const double f = u * r->cd * pneu_area_of_diameter(r->d);
    const double r_crit = pow(2.0 / (k + 1.0), k / (k - 1.0));
    const double re = ratio > r_crit ? ratio : r_crit;
    const double g = pow(re, 2.0 / k) - pow(re, (k + 1.0) / k);
    *uB = f * sqrt(2.0 * k / ((k - 1.0) * gas->R * Tu));
    *phi = sqrt(fmax(0.0, g));
    *dphi = 0.0;
    if (ratio > r_crit && g > 0.0)
      *dphi = (2.0 / k * pow(re, 2.0 / k - 1.0) - (k + 1.0) / k * pow(re, 1.0 / k)) / (2.0 * *phi);
    return;
  }
  }
  *uB = *phi = *dphi = 0.0;
}

pneu_flow_d pneu_flow_partials(const pneu_restriction *r, const pneu_gas *gas, double u,
                               double p_a, double T_a, double p_b, double T_b) {
  pneu_flow_d d = {0};
  if (!(u > 0.0)) return d;
  const double ka = p_a < P_FLOOR_ ? 0.0 : 1.0, kb = p_b < P_FLOOR_ ? 0.0 : 1.0;
  p_a = p_a < P_FLOOR_ ? P_FLOOR_ : p_a;
  p_b = p_b < P_FLOOR_ ? P_FLOOR_ : p_b;
  const int forward = p_a >= p_b; /* at Δp = 0 the flow is 0 and the laminar slope applies */
  const double pu = forward ? p_a : p_b, pd = forward ? p_b : p_a;
  const double Tu_raw = forward ? T_a : T_b;
  const double kT = Tu_raw < T_FLOOR_ ? 0.0 : 1.0;
  const double Tu = Tu_raw < T_FLOOR_ ? T_FLOOR_ : Tu_raw;
  const double ratio = pd / pu;
  const double r_lam = (r->r_lam > 0.0 && r->r_lam < 1.0) ? r->r_lam : R_LAM_DEFAULT_;
  double uB, phi, dphi, G, dpu, dpd, dTu, dTd;
  if (ratio > r_lam) {
    /* G = q·(pu - pd)·sqrt(Tu/Te), Te = w·Tu + (1 - w)·Tm, w = (pu - pd)/(pu (1 - r_lam)) */
    law_parts(r, gas, u, Tu, r_lam, &uB, &phi, &dphi);
    const double Td = (forward ? T_b : T_a) < T_FLOOR_ ? T_FLOOR_ : (forward ? T_b : T_a);
    const double w = ((pu - pd) / pu) / (1.0 - r_lam);
    const double Tm = 0.5 * (Tu + Td), Te = w * Tu + (1.0 - w) * Tm;
    const double qe = uB * phi / (1.0 - r_lam) * sqrt(Tu / Te);
    G = qe * (pu - pd);
    const double dw_dpu = pd / (pu * pu * (1.0 - r_lam)), dw_dpd = -1.0 / (pu * (1.0 - r_lam));
    const double h = -0.5 * G / Te;
    dpu = qe + h * (Tu - Tm) * dw_dpu;
    dpd = -qe + h * (Tu - Tm) * dw_dpd;
    dTu = h * (w + 0.5 * (1.0 - w)) * kT;
    dTd = h * 0.5 * (1.0 - w);
  } else {
    law_parts(r, gas, u, Tu, ratio, &uB, &phi, &dphi);
    G = uB * pu * phi;
    dpu = uB * (phi - ratio * dphi);
    dpd = uB * dphi;
    dTu = -0.5 * G / Tu * kT;
    dTd = 0.0;
  }
  if (forward) {
    d.G = G;
    d.dpa = ka * dpu;
    d.dpb = kb * dpd;
    d.dTa = dTu;
    d.dTb = dTd;
  } else {
    d.G = -G;
    d.dpa = -ka * dpd;
    d.dpb = -kb * dpu;
    d.dTb = -dTu;
    d.dTa = -dTd;
  }
  d.du = d.G / u;
  return d;
}

/* Slope of pneu_table_eval at x (the branch pneu_table_eval takes). */
static double table_slope(const pneu_table *t, double x) {
  if (t->n <= 0 || x <= t->x[0]) return 0.0;
  for (int i = 1; i < t->n; ++i)
    if (x < t->x[i]) return (t->y[i] - t->y[i - 1]) / (t->x[i] - t->x[i - 1]);
  return 0.0;
}

/* Gradient of an opening u with respect to the state: at most two entries. */
typedef struct opening_d {
  double u;
  int j[2];
  double d[2];
} opening_d;

static opening_d opening_const(double u) {
  return (opening_d){.u = u, .j = {-1, -1}, .d = {0.0, 0.0}};
}

/* Openings as openings_of() in circuit.c, with their gradients. */
typedef struct openings_d {
  opening_d sup, df, ds, f1, f2, bfill, bvent, yfill, yvent;
} openings_d;

static openings_d openings_grad(const pneu_circuit *c, const double *y) {
  const pneu_params *p = &c->p;
  const pneu_layout *L = &c->L;
  const pneu_plc *plc = &c->m.plc;
  const int spring = p->brake.type == PNEU_BRAKE_SPRING;
  openings_d o;
  opening_d brake_valve;
  if (p->control.level == PNEU_LEVEL_CIRCUIT) {
    const double s0 = p->control.spool1.stroke, s1 = p->control.spool2.stroke;
    const double s2 = p->control.spool3.stroke, s3 = p->control.spool4.stroke;
    const double u0 = y[L->xs[0]] / s0, u1 = y[L->xs[1]] / s1;
    const double u2 = y[L->xs[2]] / s2, u3 = y[L->xs[3]] / s3;
    o.sup = (opening_d){.u = u1, .j = {L->xs[1], -1}, .d = {1.0 / s1, 0.0}};
    o.df = (opening_d){.u = u1 * (1.0 - u3), .j = {L->xs[1], L->xs[3]},
                       .d = {(1.0 - u3) / s1, -u1 / s3}};
    o.ds = o.sup;
    o.f1 = o.f2 = (opening_d){.u = u0, .j = {L->xs[0], -1}, .d = {1.0 / s0, 0.0}};
    brake_valve = (opening_d){.u = u2, .j = {L->xs[2], -1}, .d = {1.0 / s2, 0.0}};
    o.yfill = opening_const(plc->brake);
    o.yvent = opening_const(1 - plc->brake);
  } else {
    o.sup = opening_const(plc->supply);
    o.df = opening_const(plc->drain_fast * plc->drain);
    o.ds = opening_const(plc->drain);
    o.f1 = opening_const(plc->sensor);
    o.f2 = opening_const(plc->feed2);
    brake_valve = opening_const(plc->brake);
    o.yfill = o.yvent = opening_const(0);
  }
  o.bfill = brake_valve;
  if (spring) {
    o.bfill.u = 1.0 - brake_valve.u;
    o.bfill.d[0] = -brake_valve.d[0];
    o.bfill.d[1] = -brake_valve.d[1];
  }
  o.bvent = o.bfill;
  o.bvent.u = 1.0 - o.bfill.u;
  o.bvent.d[0] = -o.bfill.d[0];
  o.bvent.d[1] = -o.bfill.d[1];
  return o;
}

/* A port of a restriction: a state pressure (index, T, dT/dp) or a fixed reservoir (index -1). */
typedef struct port {
  int i;
  double p, T, dT;
} port;

/* grad += sign·∇G for the flow through r at opening o between ports a and b. */
static void add_flow(double *grad, double sign, const pneu_restriction *r, const pneu_gas *gas,
                     const opening_d *o, port a, port b) {
  const pneu_flow_d f = pneu_flow_partials(r, gas, o->u, a.p, a.T, b.p, b.T);
  if (a.i >= 0) grad[a.i] += sign * (f.dpa + f.dTa * a.dT);
  if (b.i >= 0) grad[b.i] += sign * (f.dpb + f.dTb * b.dT);
  for (int k = 0; k < 2; ++k)
    if (o->j[k] >= 0) grad[o->j[k]] += sign * f.du * o->d[k];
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

  const double x = y[L->x], v = y[L->v];
  const double pa = gas->p_atm, pm = gas->p_supply, Ta = gas->T_supply;
  const port atm = {-1, pa, Ta, 0.0}, sup = {-1, pm, Ta, 0.0};
  const port P1 = {L->p1, y[L->p1], e.T1, temperature_dp(gas, y[L->p1], e.T1)};
  const port P2 = {L->p2, y[L->p2], e.T2, temperature_dp(gas, y[L->p2], e.T2)};
  const port P3 = {L->p3, y[L->p3], e.T3, temperature_dp(gas, y[L->p3], e.T3)};
  const port P4 = {L->p4, y[L->p4], e.T4, temperature_dp(gas, y[L->p4], e.T4)};
  const port P5 = {L->p5, y[L->p5], e.T5, temperature_dp(gas, y[L->p5], e.T5)};
  const openings_d o = openings_grad(c, y);

  /* net inflows of the chambers and their gradients */
  double g1[PNEU_MAX_STATES] = {0}, g2[PNEU_MAX_STATES] = {0}, g3[PNEU_MAX_STATES] = {0};
  double g4[PNEU_MAX_STATES] = {0}, g5[PNEU_MAX_STATES] = {0}, gy[PNEU_MAX_STATES] = {0};
  add_flow(g1, 1.0, &vp->supply, gas, &o.sup, sup, P1);      /* G1 */
  add_flow(g1, -1.0, &vp->feed1, gas, &o.f1, P1, P3);        /* -Gf1 */
  add_flow(g1, -1.0, &vp->feed2, gas, &o.f2, P1, P4);        /* -Gf2 */
  add_flow(g3, 1.0, &vp->feed1, gas, &o.f1, P1, P3);         /* Gf1 */
  add_flow(g4, 1.0, &vp->feed2, gas, &o.f2, P1, P4);         /* Gf2 */
  opening_d n1 = {.u = pneu_table_eval(&vp->nozzle1_area, x) / c->A_n1, .j = {L->x, -1},
                  .d = {table_slope(&vp->nozzle1_area, x) / c->A_n1, 0.0}};
  opening_d n2 = {.u = pneu_table_eval(&vp->nozzle2_area, x) / c->A_n2, .j = {L->x, -1},
                  .d = {table_slope(&vp->nozzle2_area, x) / c->A_n2, 0.0}};
  add_flow(g3, -1.0, &vp->nozzle1, gas, &n1, P3, atm);       /* -Gn1 */
  add_flow(g4, -1.0, &vp->nozzle2, gas, &n2, P4, atm);       /* -Gn2 */
  add_flow(g2, -1.0, &vp->drain_fast, gas, &o.df, P2, atm);  /* -G2 */
  add_flow(g2, -1.0, &vp->drain_slow, gas, &o.ds, P2, atm);
  add_flow(g5, 1.0, &vp->brake_fill, gas, &o.bfill, sup, P5); /* Gb */
  add_flow(g5, -1.0, &vp->brake_vent, gas, &o.bvent, P5, atm);

  const double S = c->S;
  /* chamber 1: W1 = S (x + x01), V̇ = S v */
  {
    double *row = J + (size_t)L->p1 * (size_t)n;
    const double Gn = e.G1 - e.Gf1 - e.Gf2, p1 = P1.p;
    chamber_row(row, gas, n, L->p1, e.T1, P1.dT, e.W1, S * v, Gn, g1);
    const double dp = pneu_chamber_dpdt(gas, p1, e.W1, S * v, Gn);
    const double nk = gas->thermal == PNEU_THERMAL_ISOTHERMAL ? 1.0 : gas->k;
    row[L->x] += -dp / e.W1 * S;
    row[L->v] += -nk * p1 * S / e.W1;
  }
  /* chamber 2: W2 = S (L - x + x02), V̇ = -S v */
  {
    double *row = J + (size_t)L->p2 * (size_t)n;
    const double p2 = P2.p;
    chamber_row(row, gas, n, L->p2, e.T2, P2.dT, e.W2, -S * v, -e.G2, g2);
    const double dp = pneu_chamber_dpdt(gas, p2, e.W2, -S * v, -e.G2);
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
      const double dp = pneu_chamber_dpdt(gas, P5.p, e.W5, e.dW5, e.Gb);
      const double nk = gas->thermal == PNEU_THERMAL_ISOTHERMAL ? 1.0 : gas->k;
      row[L->xt] += -dp / e.W5 * 2.0 * c->St;
      row[L->vt] += -nk * P5.p * 2.0 * c->St / e.W5;
    }
  }
  /* pilot channel (circuit level) */
  if (L->py >= 0) {
    const port PY = {L->py, y[L->py], e.Ty, temperature_dp(gas, y[L->py], e.Ty)};
    add_flow(gy, 1.0, &vp->pilot, gas, &o.yfill, sup, PY);
    add_flow(gy, -1.0, &vp->pilot, gas, &o.yvent, PY, atm);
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
