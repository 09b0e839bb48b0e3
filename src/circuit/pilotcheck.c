/*
 * Component type "pilot_check": a pilot-operated check valve (ISO 1219), as a part whose ports
 * are its two paths (lift.h): port a names its pilot's chamber (X), and the restrictions that
 * follow its ports are its paths, each with its own flow law and datasheet values:
 *     A_B    the check valve, free from the restriction's port a to its port b once
 *            p_a - p_b > p_cr:  g = p_a - p_b - p_cr, u = g/(g + p_cr)   (its own pressures)
 *     pilot  unlocked by the pilot, both ways, while p_X - p_a(mb) > p_pilot:
 *            g = (p_X - p_amb) - p_pilot, u = g/(g + p_band)
 * (the poppet law of the check and relief valves; assumed). A load the check valve holds (the
 * cylinder's chamber on port b of the check path and a of the pilot path) is let down only
 * while the pilot is pressurised. Each switch is an event located by the solver; the check
 * path's events are named after its restriction ("PC_in opened"), the pilot's after the port
 * ("PC.pilot opened").
 *
 *   {"name": "PC", "type": "pilot_check", "a": "other_side", "params": {"p_pilot": "2 bar"}},
 *   {"name": "PC_in", "type": "restriction", "a": "line", "b": "load", "open": "PC.A_B", ...},
 *   {"name": "PC_out", "type": "restriction", "a": "load", "b": "line", "open": "PC.pilot", ...}
 */
#include <stddef.h>

#include "circuit/frag.h"
#include "circuit/lift.h"

typedef struct pneu_pilot_check {
  double p_crack; /* [Pa] the check valve's cracking difference */
  double p_pilot; /* [Pa] gauge pilot pressure that unlocks it */
  double p_band;  /* [Pa] the pilot's lift: half open p_band past p_pilot */
} pneu_pilot_check;

static const pneu_part_port ports[] = {
    PNEU_LIFT_PORT("A_B", 0, "pilot-operated check valve: free a → b of its path past p_cr"),
    PNEU_LIFT_PORT("pilot", 1, "pilot-operated check valve: both ways while p_X > p_pilot"),
};
static const size_t nports = sizeof ports / sizeof ports[0];

const pneu_part_desc pneu_pilot_check_part =
    PNEU_LIFT_PART("pilot-operated check valve",
                   "pilot-operated check valve (pilot_check)", ports, nports);

static void spec(const pneu_netlist_def *d, int comp, int path, pneu_lift_spec *out) {
  const pneu_component_def *c = &d->c[comp];
  const pneu_pilot_check *q = (const pneu_pilot_check *)(const void *)&c->own_params;
  *out = path == 0 ? (pneu_lift_spec){NULL, NULL, 1.0, q->p_crack, q->p_crack, 1}
                   : (pneu_lift_spec){c->a, NULL, 1.0, q->p_pilot, q->p_band, 0};
}

const pneu_lift_kind pneu_pilot_check_kind = {&pneu_pilot_check_part, 1,
                                              {"the chamber of its pilot", ""}, spec};

const pneu_param_info pneu_pilot_check_frag[] = {
    PNEU_ROW_REAL("p_crack", offsetof(pneu_pilot_check, p_crack), 2e4, 100, 1e6, 0, "Pa",
                  "p_cr", "", "assumed", "cracking difference of the check valve (path A_B)"),
    PNEU_ROW_REAL("p_pilot", offsetof(pneu_pilot_check, p_pilot), 2e5, 0, 1e7,
                  PNEU_RANGE_MIN_OPEN, "Pa", "", "", "assumed",
                  "gauge pilot pressure above which the valve is unlocked (path pilot)"),
    PNEU_ROW_REAL("p_band", offsetof(pneu_pilot_check, p_band), 2e4, 100, 1e6, 0, "Pa", "", "",
                  "assumed", "the pilot's lift: half open p_band past p_pilot"),
};
const size_t pneu_pilot_check_nfrag =
    sizeof pneu_pilot_check_frag / sizeof pneu_pilot_check_frag[0];
