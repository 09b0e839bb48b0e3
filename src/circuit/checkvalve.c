/*
 * Component type "check_throttle": the throttle with a check valve ДР1/ДР2 of Fig. 2. Metered
 * flow through the throttle both ways, and nearly free flow through the check valve from port
 * b to port a once the pressure difference exceeds the cracking pressure p_cr:
 *     G(a -> b) = G_thr(u; a, b) - s·G_chk(u_c; b, a),     eqs. (12)-(16) for both laws,
 *     g = p_b - p_a - p_cr,   s = 1 while g > 0 (open), 0 while g < 0 (closed),
 *     u_c = g / (g + p_cr)    (the poppet lifts as the difference grows past cracking:
 *                              half open at g = p_cr, fully open as g -> infinity; assumed)
 * u is the edge's opening source (default: open). Parameters: valve.NAME.throttle.*,
 * valve.NAME.check.*, valve.NAME.p_crack (src/circuit/params.c).
 *
 * The switch is an event-located switch (the indicator g, root-found by the solver, the mode
 * in pneu_modes.edge), not a smoothing: with u_c = 0 at g = 0 the flow is continuous at the
 * switch, and locating g = 0 keeps the kink of the flow there out of the integrator's steps
 * (the project's rule: switches are events, smoothing only where documented and tested).
 */
#include "circuit/circuit.h"
#include "circuit/frag.h"

static const pneu_check_throttle *params_of(const pneu_circuit *c, const pneu_edge *ed) {
  return (const pneu_check_throttle *)(const void *)((const char *)&c->p + ed->restriction_off);
}

/* The poppet's lift at g past cracking (0 if g <= 0) and du/dg (netlist.h). */
double pneu_poppet_lift(double g, double p_cr, double *du) {
  if (!(g > 0.0)) {
    *du = 0.0;
    return 0.0;
  }
  const double s = g + p_cr;
  *du = p_cr / (s * s);
  return g / s;
}

static double flow(const pneu_circuit *c, const pneu_edge *ed, int k, const pneu_eval *e) {
  const pneu_check_throttle *ct = params_of(c, ed);
  const int a = ed->a, b = ed->b;
  double G = pneu_flow_sigma(&ct->throttle, &c->p.gas, e->o[k].u, e->p[a], e->T[a], e->sig[a],
                             e->p[b], e->T[b], e->sig[b]);
  if (c->m.edge[k]) {
    double du;
    const double uc = pneu_poppet_lift(e->p[b] - e->p[a] - ct->p_crack, ct->p_crack, &du);
    G -= pneu_flow_sigma(&ct->check, &c->p.gas, uc, e->p[b], e->T[b], e->sig[b], e->p[a],
                         e->T[a], e->sig[a]);
  }
  return G;
}

static void grad(const pneu_circuit *c, const pneu_edge *ed, int k, const pneu_eval *e,
                 pneu_jport pa, pneu_jport pb, double *ga, double *gb) {
  const pneu_check_throttle *ct = params_of(c, ed);
  const pneu_flow_d f =
      pneu_flow_partials(&ct->throttle, &c->p.gas, e->o[k].u, pa.p, pa.T, pb.p, pb.T);
  pneu_edge_add_flow_grad(ga, gb, &f, &e->o[k], pa, pb);
  if (!c->m.edge[k]) return;
  double du;
  const double uc = pneu_poppet_lift(pb.p - pa.p - ct->p_crack, ct->p_crack, &du);
  /* the check flow goes b -> a; its opening depends on p_b (+du) and p_a (-du) */
  const pneu_opening oc = {.u = uc, .j = {pb.i, pa.i}, .d = {du, -du}};
  const pneu_flow_d fc = pneu_flow_partials(&ct->check, &c->p.gas, uc, pb.p, pb.T, pa.p, pa.T);
  pneu_edge_add_flow_grad(gb, ga, &fc, &oc, pb, pa);
}

static double indicator(const pneu_circuit *c, const pneu_edge *ed, double pa, double pb) {
  return pb - pa - params_of(c, ed)->p_crack;
}

const pneu_edge_ops pneu_check_throttle_ops = {
    .flow = flow,
    .grad = grad,
    .indicator = indicator,
    .switch_name = "check valve",
    .nparts = 2,
    .part = {offsetof(pneu_check_throttle, throttle), offsetof(pneu_check_throttle, check)}};

/* The parameters an instance carries (inline "params": {...}, docs/extending.md): keys relative
 * to the instance, offsets in its pneu_check_throttle; defaults those of ДР1 (assumed). */
const pneu_param_info pneu_check_throttle_frag[] = {
    PNEU_RESTRICTION_ROWS("throttle.", offsetof(pneu_check_throttle, throttle), 0.0004, "",
                          "assumed", 100, "", "assumed", "metering throttle (both ways)"),
    PNEU_RESTRICTION_ROWS("check.", offsetof(pneu_check_throttle, check), 0.004, "", "assumed",
                          10, "", "assumed", "check valve when open (port b → port a)"),
    PNEU_ROW_REAL("p_crack", offsetof(pneu_check_throttle, p_crack), 2e4, 100, 1e6, 0, "Pa", "",
                  "Fig. 2", "assumed", "cracking pressure difference p_b - p_a of the check valve")};
const size_t pneu_check_throttle_nfrag =
    sizeof pneu_check_throttle_frag / sizeof pneu_check_throttle_frag[0];
