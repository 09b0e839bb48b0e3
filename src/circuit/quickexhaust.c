/*
 * Component type "quick_exhaust": a quick-exhaust valve (ISO 1219), as a part whose ports are
 * its two paths (lift.h): port a names its inlet's chamber (P, from the directional valve),
 * port b its outlet's (A, at the cylinder), and the restrictions that follow its ports are its
 * paths, each with its own flow law and datasheet values:
 *     P_A (inlet -> outlet)     open while p_P - p_A > p_cr:   g = p_P - p_A - p_cr
 *     A_R (outlet -> exhaust)   open while p_A - p_P > p_cr:   g = p_A - p_P - p_cr
 *     u = g/(g + p_cr)   (the lip seal's lift: half open at twice the switching difference;
 *                         assumed, the poppet law of the check valve)
 * so the cylinder fills through the valve and, once its inlet is vented, exhausts straight to
 * the atmosphere through A_R instead of back through the lines. Each switch is an event
 * located by the solver.
 */
#include <stddef.h>

#include "circuit/frag.h"
#include "circuit/lift.h"

typedef struct pneu_quick_exhaust {
  double p_crack; /* [Pa] the pressure difference that moves the seal */
} pneu_quick_exhaust;

static const pneu_part_port ports[] = {
    PNEU_LIFT_PORT("P_A", 0, "quick-exhaust path P → A (inlet → outlet), p_P - p_A > p_cr"),
    PNEU_LIFT_PORT("A_R", 1, "quick-exhaust path A → R (outlet → exhaust), p_A - p_P > p_cr"),
};
static const size_t nports = sizeof ports / sizeof ports[0];

const pneu_part_desc pneu_quick_exhaust_part =
    PNEU_LIFT_PART("quick-exhaust valve",
                   "quick-exhaust valve (quick_exhaust)", ports, nports);

static void spec(const pneu_netlist_def *d, int comp, int path, pneu_lift_spec *out) {
  const pneu_component_def *c = &d->c[comp];
  const pneu_quick_exhaust *q = (const pneu_quick_exhaust *)(const void *)&c->own_params;
  const double pcr = q->p_crack;
  *out = path == 0 ? (pneu_lift_spec){c->a, c->b, 1.0, pcr, pcr, 0}
                   : (pneu_lift_spec){c->b, c->a, 1.0, pcr, pcr, 0};
}

const pneu_lift_kind pneu_quick_exhaust_kind = {
    &pneu_quick_exhaust_part, 2, {"its inlet's chamber", "its outlet's chamber"}, spec};

const pneu_param_info pneu_quick_exhaust_frag[] = {
    PNEU_ROW_REAL("p_crack", offsetof(pneu_quick_exhaust, p_crack), 2e4, 100, 1e6, 0, "Pa",
                  "p_cr", "", "assumed",
                  "pressure difference that moves the seal (either way)"),
};
const size_t pneu_quick_exhaust_nfrag =
    sizeof pneu_quick_exhaust_frag / sizeof pneu_quick_exhaust_frag[0];
