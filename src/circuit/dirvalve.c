/*
 * Component types "valve_2_2", "valve_3_2", "valve_5_2" and "valve_5_3": the directional
 * valves of ISO 1219 as parts (parts.h) whose ports are their flow paths (dirvalve.h). A path
 * is a restriction of the netlist naming the port, with its own flow law and datasheet values:
 *
 *   {"name": "V1", "type": "valve_5_2", "a": "open", "params": {"delay": "10 ms", "tau": "4 ms"}},
 *   {"name": "V1_PA", "type": "restriction", "a": "supply", "b": "left", "open": "V1.P_A",
 *    "params": {"law": "iso6358", "C": "2.5 l/(s.bar)", "b": 0.3}}
 *
 * Ports (paths) and their openings, s the spool position (a state, dirvalve_switch.c):
 *   2/2 normally closed   P_A = s
 *   3/2 normally closed   P_A = s,  A_R = 1 - s
 *   5/2                   P_A = s,  B_S = s,  P_B = 1 - s,  A_R = 1 - s   (rest: P -> B, A -> R)
 *   5/3, s in [-1, 1], s+ = s on the side a (s > 0), s- = -s on the side b (s < 0), else 0:
 *     closed centre       P_A = s+,      B_S = s+,      P_B = s-,      A_R = s-
 *     exhaust centre      P_A = s+,      B_S = 1 - s-,  P_B = s-,      A_R = 1 - s+
 *     pressure centre     P_A = 1 - s-,  B_S = s+,      P_B = 1 - s+,  A_R = s-
 * The side is a mode that changes where the solver locates s = 0 (the spool through its
 * centre), so no path's opening has a kink inside a step. The actuators: port a (and b, for a
 * detent valve's second solenoid and the 5/3's) names a switching signal (solenoid) or the
 * chamber of a pilot. Nothing here is compared by type name: each type is its descriptor.
 */
#include <stddef.h>
#include <stdio.h>
#include <string.h>

#include "circuit/circuit.h"
#include "circuit/dirvalve.h"
#include "circuit/frag.h"
#include "circuit/sources.h"
#include "circuit/types.h"

const char *const pneu_dirvalve_actuation_names[] = {"solenoid", "pilot", NULL};
const char *const pneu_dirvalve_return_names[] = {"spring", "detent", NULL};
const char *const pneu_dirvalve_centre_names[] = {"closed", "exhaust", "pressure", NULL};

enum { P_A = 0, B_S = 1, P_B = 2, A_R = 3 };

#define PATH_(path, inv) {PNEU_PF_VALVE, path, inv, PNEU_VIA_SELF}
#define PORT_(name, path, inv, label) {name, {PATH_(path, inv)}, {PATH_(path, inv)}, 0, label}
static const pneu_part_port ports22[] = {
    PORT_("P_A", P_A, 0, "2/2 valve path P → A (1 → 2), open when actuated"),
};
static const pneu_part_port ports32[] = {
    PORT_("P_A", P_A, 0, "3/2 valve path P → A (1 → 2), open when actuated"),
    PORT_("A_R", A_R, 1, "3/2 valve path A → R (2 → 3), open at rest"),
};
static const pneu_part_port ports52[] = {
    PORT_("P_A", P_A, 0, "5/2 valve path P → A (1 → 4), open when actuated"),
    PORT_("B_S", B_S, 0, "5/2 valve path B → S (2 → 3), open when actuated"),
    PORT_("P_B", P_B, 1, "5/2 valve path P → B (1 → 2), open at rest"),
    PORT_("A_R", A_R, 1, "5/2 valve path A → R (4 → 5), open at rest"),
};
static const pneu_part_port ports53[] = {
    PORT_("P_A", P_A, 0, "5/3 valve path P → A (1 → 4): position a (solenoid a)"),
    PORT_("B_S", B_S, 0, "5/3 valve path B → S (2 → 3): position a, exhaust centre"),
    PORT_("P_B", P_B, 0, "5/3 valve path P → B (1 → 2): position b (solenoid b)"),
    PORT_("A_R", A_R, 0, "5/3 valve path A → R (4 → 5): position b, exhaust centre"),
};
#undef PORT_
#undef PATH_
static const size_t n22 = sizeof ports22 / sizeof ports22[0],
                    n32 = sizeof ports32 / sizeof ports32[0],
                    n52 = sizeof ports52 / sizeof ports52[0],
                    n53 = sizeof ports53 / sizeof ports53[0];

#define DESC_(label_, what_, ports_, n)                                                    \
  {.role = PNEU_PART_VALVE, .label = label_, .levels = PNEU_PART_PROGRAM | PNEU_PART_CIRCUIT, \
   .proportional = 0, .what = what_, .needs = "", .spools = NULL, .ports = ports_, .nports = &n}
const pneu_part_desc pneu_valve22_part =
    DESC_("2/2 directional valve", "directional valve 2/2 (valve_2_2)", ports22, n22);
const pneu_part_desc pneu_valve32_part =
    DESC_("3/2 directional valve", "directional valve 3/2 (valve_3_2)", ports32, n32);
const pneu_part_desc pneu_valve52_part =
    DESC_("5/2 directional valve", "directional valve 5/2 (valve_5_2)", ports52, n52);
const pneu_part_desc pneu_valve53_part =
    DESC_("5/3 directional valve", "directional valve 5/3 (valve_5_3)", ports53, n53);
#undef DESC_

/* The parameters an instance carries. The defaults are a typical small solenoid valve's
 * datasheet (switching time 10-20 ms: a delay of 5 ms and a time constant of 3 ms; pilot
 * valves switch from about 2 bar): assumed. */
#define ROWS_                                                                                   \
  PNEU_ROW_ENUM("actuation", offsetof(pneu_dirvalve_params, actuation), 0,                      \
                pneu_dirvalve_actuation_names, "", "", "assumed",                               \
                "what switches the valve: a solenoid on a switching signal (ports a, b: "       \
                "the signal) or a pilot pressure (ports a, b: the pilot chamber)"),             \
  PNEU_ROW_ENUM("return", offsetof(pneu_dirvalve_params, ret), 0, pneu_dirvalve_return_names,  \
                "", "", "assumed",                                                              \
                "spring: the valve returns to its rest (5/3: its centre) when not actuated; "   \
                "detent: it holds its position until the other actuator (port b) acts"),        \
  PNEU_ROW_REAL("delay", offsetof(pneu_dirvalve_params, delay), 0.005, 0, 1, 0, "s", "t_d",     \
                "", "assumed",                                                                  \
                "switching delay from the actuator's change to the spool's start (a located "   \
                "timer)"),                                                                      \
  PNEU_ROW_REAL("tau", offsetof(pneu_dirvalve_params, tau), 0.003, 0, 1, 0, "s", "T_v", "",     \
                "assumed",                                                                      \
                "first-order time constant of the opening, ds/dt = (s* - s)/T_v (0: a step); "  \
                "90 % open at t_d + T_v ln 10"),                                                \
  PNEU_ROW_REAL("p_pilot", offsetof(pneu_dirvalve_params, p_pilot), 2e5, 0, 1e7,                \
                PNEU_RANGE_MIN_OPEN, "Pa", "p_pil", "", "assumed",                            \
                "pilot actuation: gauge pilot pressure above which the pilot actuates")
const pneu_param_info pneu_dirvalve_frag[] = {ROWS_};
const size_t pneu_dirvalve_nfrag = sizeof pneu_dirvalve_frag / sizeof pneu_dirvalve_frag[0];
const pneu_param_info pneu_dirvalve53_frag[] = {
    ROWS_, PNEU_ROW_ENUM("centre", offsetof(pneu_dirvalve_params, centre), 0,
                         pneu_dirvalve_centre_names, "", "", "ISO 1219",
                         "the centre position: all ports closed, A and B to exhaust, or P to "
                         "A and B")};
const size_t pneu_dirvalve53_nfrag =
    sizeof pneu_dirvalve53_frag / sizeof pneu_dirvalve53_frag[0];
#undef ROWS_
_Static_assert(sizeof(pneu_dirvalve_params) <= sizeof(pneu_own_params),
               "a directional valve's parameters fit");

static const pneu_dirvalve_params *params_of(const pneu_component_def *c) {
  return (const pneu_dirvalve_params *)(const void *)&c->own_params;
}

pneu_factor pneu_dirvalve_factor(const pneu_netlist_def *d, int comp, int path, int inv) {
  pneu_factor f = {.kind = PNEU_SIG_VALVE, .invert = inv, .arg = comp, .scale = 0.0, .ix = -1};
  const pneu_comp_type *t = comp >= 0 ? pneu_comp_type_find(d->c[comp].type) : NULL;
  if (!t || t->part != &pneu_valve53_part) return f; /* two positions: s or 1 - s */
  /* the 5/3: each path the side a (+1) or b (-1) of its spool, or its complement */
  static const struct {
    signed char side, inv;
  } map[3][4] = {/* P_A, B_S, P_B, A_R */
                 {{1, 0}, {1, 0}, {-1, 0}, {-1, 0}},  /* closed centre */
                 {{1, 0}, {-1, 1}, {-1, 0}, {1, 1}},  /* exhaust centre */
                 {{-1, 1}, {1, 0}, {1, 1}, {-1, 0}}}; /* pressure centre */
  const int centre = d->c[comp].own ? params_of(&d->c[comp])->centre : 0;
  f.scale = map[centre][path].side;
  f.invert = map[centre][path].inv;
  return f;
}

/* The number of actuators of valve component c of type t: 2 for a detent valve (set, reset)
 * and the 5/3 (a, b), 1 for a spring-return two-position valve. */
static int actuators(const pneu_comp_type *t, const pneu_component_def *c) {
  return t->part == &pneu_valve53_part || (c->own && params_of(c)->ret == 1) ? 2 : 1;
}

int pneu_dirvalve_positions(const pneu_part_desc *pd) {
  if (pd == &pneu_valve53_part) return 3;
  return pd == &pneu_valve22_part || pd == &pneu_valve32_part || pd == &pneu_valve52_part ? 2
                                                                                          : 0;
}

/* 1 if factor f changes only at events: a switching signal (a PLC command, a constant, a
 * named signal: signals.h). */
static int switching(const pneu_factor *f) {
  return f->kind == PNEU_SIG_ONE || f->kind == PNEU_SIG_PLC || f->kind == PNEU_SIG_SIGNAL;
}

int pneu_part_paths_only(const pneu_component_def *c, const pneu_comp_type *t, char *why,
                         size_t n) {
  if (!c->open[0] && !c->volume[0]) return 1;
  snprintf(why, n, "netlist.%s.%s: a %s takes no %s: its paths are restrictions that name its "
           "ports (\"open\": \"%s.%s\")", c->name, c->open[0] ? "open" : "volume", c->type,
           c->open[0] ? "open" : "volume", c->name, t->part->ports[0].name);
  return 0;
}

int pneu_dirvalve_check(const pneu_params *p, const pneu_netlist_def *d, int i, char *why,
                        size_t n, int *port) {
  const pneu_component_def *c = &d->c[i];
  const pneu_comp_type *t = pneu_comp_type_find(c->type);
  *port = 2;
  if (!pneu_part_paths_only(c, t, why, n)) return 0;
  if (c->params[0] && !c->own) {
    snprintf(why, n, "netlist.%s.params: a %s carries its own parameters (an object of its "
             "keys or a group of the file's \"groups\")", c->name, c->type);
    return 0;
  }
  int before = 0;
  for (int j = 0; j < i; ++j) {
    const pneu_comp_type *tj = pneu_comp_type_find(d->c[j].type);
    if (tj && tj->part && pneu_dirvalve_positions(tj->part)) ++before;
  }
  if (before >= PNEU_MAX_DIRVALVES) {
    *port = -1;
    snprintf(why, n, "netlist.%s: more than %d directional valves", c->name, PNEU_MAX_DIRVALVES);
    return 0;
  }
  const int pilot = c->own && params_of(c)->actuation == 1, nact = actuators(t, c);
  const char *given[2] = {c->a, c->b};
  for (int k = 0; k < 2; ++k) {
    const char *pn = k ? "b" : "a";
    *port = k;
    if (k >= nact) {
      if (!given[k][0]) continue;
      snprintf(why, n, "netlist.%s.b: a spring-return %s has one actuator (port a); port b is "
               "the second one of a detent valve (\"return\": \"detent\") or of a 5/3",
               c->name, c->type);
      return 0;
    }
    if (!given[k][0]) {
      if (pilot)
        snprintf(why, n, "netlist.%s.%s: the %s's pilot %s is joined to nothing: name the "
                 "chamber of its pilot pressure", c->name, pn, c->type, pn);
      else
        snprintf(why, n, "netlist.%s.%s: no solenoid driven: solenoid %s of the %s needs its "
                 "switching signal (\"%s\": a signal such as \"SEQ.Y1\", a PLC command of an "
                 "on/off distributor \"PART.PORT\", or \"open\")", c->name, pn, pn, c->type,
                 pn);
      return 0;
    }
    if (pilot) {
      const int j = pneu_net_def_find(d, given[k]);
      const int kind = j >= 0 ? pneu_comp_kind_of(d->c[j].type) : -1;
      if (kind != PNEU_COMP_CHAMBER && kind != PNEU_COMP_RESERVOIR) {
        snprintf(why, n, "netlist.%s.%s: joined to \"%s\", %s: a pilot takes a chamber or a "
                 "reservoir", c->name, pn, given[k],
                 j >= 0 ? "which is no chamber" : "which is not a component");
        return 0;
      }
      continue;
    }
    pneu_layout L;
    memset(&L, 0, sizeof L);
    pneu_opening_src o;
    const char *via[2];
    char w[768];
    if (!pneu_open_source(p, &L, NULL, d, given[k], 0, &o, via, w, sizeof w)) {
      snprintf(why, n, "netlist.%s.%s: solenoid %s: %s", c->name, pn, pn, w);
      return 0;
    }
    if (o.nf == 0) {
      snprintf(why, n, "netlist.%s.%s: no solenoid driven: \"%s\" never energises solenoid %s "
               "of the %s", c->name, pn, given[k], pn, c->type);
      return 0;
    }
    for (int f = 0; f < o.nf; ++f)
      if (!switching(&o.f[f])) {
        snprintf(why, n, "netlist.%s.%s: \"%s\" is a continuous opening (a spool's position, "
                 "a table, a valve's path), not a switching signal: a solenoid takes a signal "
                 "that changes at events", c->name, pn, given[k]);
        return 0;
      }
  }
  *port = -1;
  return 1;
}
