/*
 * Component type "relief": a relief valve guarding the chamber on port a, venting into port b
 * (usually the atmosphere) once the difference exceeds its cracking pressure:
 *     g = p_a - p_b - p_cr,   G(a -> b) = s·G_v(u_r; a, b),   u_r = g / (g + p_cr),
 * G_v the restriction law of eqs. (12)-(16) (any law: quadratic, ISO 6358, nozzle) at full
 * opening scaled by u_r, s = 1 while g > 0 (open), 0 while g < 0 (shut). The poppet lifts as
 * the difference grows past cracking (u_r = 0 at cracking, half open at g = p_cr, fully open as
 * g -> infinity; assumed, as the check valve of checkvalve.c). Any number of instances, each
 * with its own parameters (an inline "params" or the fragment's defaults; no group of the
 * drive's table): the restriction's keys and p_crack.
 *
 * The switch is event-located (the indicator g, root-found by the solver, the mode in
 * pneu_modes.edge), not a smoothing: u_r = 0 at g = 0, so the flow is continuous at the switch
 * and the shut valve passes nothing. Its flow is a trace column of its own (G_NAME_kg_s).
 */
#include "circuit/circuit.h"
#include "circuit/frag.h"

/* An instance's parameters (its own: pneu_component_def.own_params). */
typedef struct pneu_relief {
  pneu_restriction valve; /* the open valve at full lift, a -> b */
  double p_crack;         /* [Pa] cracking pressure difference p_a - p_b */
} pneu_relief;
_Static_assert(sizeof(pneu_relief) <= sizeof(pneu_own_params), "a relief valve's parameters fit");

static const pneu_relief *params_of(const pneu_circuit *c, const pneu_edge *ed) {
  return (const pneu_relief *)(const void *)((const char *)&c->p + ed->restriction_off);
}

static double flow(const pneu_circuit *c, const pneu_edge *ed, int k, const pneu_eval *e) {
  if (!c->m.edge[k]) return 0.0;
  const pneu_relief *r = params_of(c, ed);
  const int a = ed->a, b = ed->b;
  double du;
  const double u = pneu_poppet_lift(e->p[a] - e->p[b] - r->p_crack, r->p_crack, &du);
  return pneu_flow_sigma(&r->valve, &c->p.gas, u, e->p[a], e->T[a], e->sig[a], e->p[b], e->T[b],
                         e->sig[b]);
}

static void grad(const pneu_circuit *c, const pneu_edge *ed, int k, const pneu_eval *e,
                 pneu_jport pa, pneu_jport pb, double *ga, double *gb) {
  (void)e;
  if (!c->m.edge[k]) return;
  const pneu_relief *r = params_of(c, ed);
  double du;
  const double u = pneu_poppet_lift(pa.p - pb.p - r->p_crack, r->p_crack, &du);
  /* the lift grows with p_a (+du) and falls with p_b (-du) */
  const pneu_opening o = {.u = u, .j = {pa.i, pb.i}, .d = {du, -du}};
  const pneu_flow_d f = pneu_flow_partials(&r->valve, &c->p.gas, u, pa.p, pa.T, pb.p, pb.T);
  pneu_edge_add_flow_grad(ga, gb, &f, &o, pa, pb);
}

static double indicator(const pneu_circuit *c, const pneu_edge *ed, double pa, double pb) {
  return pa - pb - params_of(c, ed)->p_crack;
}

const pneu_edge_ops pneu_relief_ops = {.flow = flow,
                                       .grad = grad,
                                       .indicator = indicator,
                                       .switch_name = "relief valve",
                                       .nparts = 1,
                                       .part = {offsetof(pneu_relief, valve)},
                                       .flow_column = 1};

/* The parameters an instance carries: the valve at full lift (a 4 mm orifice, assumed) and its
 * cracking pressure (1 bar, assumed). */
const pneu_param_info pneu_relief_frag[] = {
    PNEU_RESTRICTION_ROWS("", offsetof(pneu_relief, valve), 0.004, "", "assumed", 20, "",
                          "assumed", "relief valve at full lift"),
    PNEU_ROW_REAL("p_crack", offsetof(pneu_relief, p_crack), 1e5, 100, 1e7, 0,
                  "Pa", "p_cr", "", "assumed",
                  "cracking pressure difference p_a - p_b of the relief valve"),
};
const size_t pneu_relief_nfrag = sizeof pneu_relief_frag / sizeof pneu_relief_frag[0];
