/*
 * Component type "regulator": a pressure regulator, a reducing valve with relief (ISO 1219:
 * the relieving regulator), as a part whose ports are its two paths (lift.h): port a names the
 * chamber it regulates (its outlet, A), and the restrictions of the netlist that follow its
 * ports are its paths, each with its own flow law and datasheet values:
 *     P_A (supply -> outlet)   open while p_A - p_a < p_set:         g = p_set - (p_A - p_a)
 *     A_R (outlet -> exhaust)  open while p_A - p_a > p_set + Δp_r:  g = p_A - p_a - p_set - Δp_r
 *     u = g/(g + p_band)  (half open p_band past its switching pressure; assumed, the poppet law
 *                          of the check and relief valves)
 * p_a the drive's ambient, pressures gauge against it. Between p_set and p_set + Δp_r both
 * paths are shut (the regulator's dead band). Each switch is an event located by the solver.
 *
 *   {"name": "REG", "type": "regulator", "a": "A", "params": {"p_set": "4 bar"}},
 *   {"name": "REG_PA", "type": "restriction", "a": "supply", "b": "A", "open": "REG.P_A",
 *    "params": {"law": "iso6358", "qn": "1000 l/min"}},
 *   {"name": "REG_AR", "type": "restriction", "a": "A", "b": "atm", "open": "REG.A_R", ...}
 */
#include <stddef.h>

#include "circuit/frag.h"
#include "circuit/lift.h"

typedef struct pneu_regulator {
  double p_set;   /* [Pa] set outlet pressure, gauge */
  double p_band;  /* [Pa] proportional band: half open p_band past the switching pressure */
  double dp_relief; /* [Pa] the relief opens this far above p_set */
} pneu_regulator;
_Static_assert(sizeof(pneu_regulator) <= sizeof(pneu_own_params), "a regulator's parameters fit");

static const pneu_part_port ports[] = {
    PNEU_LIFT_PORT("P_A", 0, "regulator path P → A (supply → outlet), open below p_set"),
    PNEU_LIFT_PORT("A_R", 1, "regulator path A → R (outlet → exhaust), above p_set + dp_relief"),
};
static const size_t nports = sizeof ports / sizeof ports[0];

const pneu_part_desc pneu_regulator_part =
    PNEU_LIFT_PART("pressure regulator (reducing valve with relief)",
                   "pressure regulator (regulator)", ports, nports);

static void spec(const pneu_netlist_def *d, int comp, int path, pneu_lift_spec *out) {
  const pneu_component_def *c = &d->c[comp];
  const pneu_regulator *r = (const pneu_regulator *)(const void *)&c->own_params;
  *out = path == 0 ? (pneu_lift_spec){c->a, NULL, -1.0, -r->p_set, r->p_band, 0}
                   : (pneu_lift_spec){c->a, NULL, 1.0, r->p_set + r->dp_relief, r->p_band, 0};
}

const pneu_lift_kind pneu_regulator_kind = {&pneu_regulator_part, 1,
                                            {"the chamber it regulates", ""}, spec};

/* Defaults assumed: a regulator set to 4 bar, its poppet half open 0.2 bar off its switching
 * pressure, relieving 0.2 bar above its setting. */
const pneu_param_info pneu_regulator_frag[] = {
    PNEU_ROW_REAL("p_set", offsetof(pneu_regulator, p_set), 4e5, 0, 1e7, PNEU_RANGE_MIN_OPEN,
                  "Pa", "p_set", "", "assumed", "set outlet pressure (gauge)"),
    PNEU_ROW_REAL("p_band", offsetof(pneu_regulator, p_band), 2e4, 100, 1e6, 0, "Pa", "",
                  "", "assumed",
                  "proportional band: a path is half open p_band past its switching pressure"),
    PNEU_ROW_REAL("dp_relief", offsetof(pneu_regulator, dp_relief), 2e4, 0, 1e6, 0, "Pa", "",
                  "", "assumed",
                  "relief offset: the outlet vents above p_set + dp_relief"),
};
const size_t pneu_regulator_nfrag = sizeof pneu_regulator_frag / sizeof pneu_regulator_frag[0];
