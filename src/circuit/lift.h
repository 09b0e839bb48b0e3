/*
 * Pressure-switched paths (lift.c): the ports of the parts whose paths open by pressures that
 * are not the path's own, the pressure regulator (regulator.c) and the quick-exhaust valve
 * (quickexhaust.c). Each such port's opening is a poppet's lift
 *     g = σ·(p_x - p_y) - p_off,   u = g/(g + w) while g > 0 (open), 0 while g < 0 (shut),
 * p_x, p_y the pressures of two nodes the part's ports name (or the ambient), the switch at
 * g = 0 located by the solver (one indicator per path, the mode in pneu_modes.lift): u = 0
 * there, so the flow is continuous and the shut path passes nothing. The part's file says, per
 * path, which nodes and what σ, p_off and w are (pneu_lift_kind).
 */
#ifndef PNEU_CIRCUIT_LIFT_H
#define PNEU_CIRCUIT_LIFT_H

#include <stddef.h>

#include "circuit/netlist.h"
#include "circuit/parts.h"
#include "pneudrive/params.h"
#include "pneudrive/trace.h"

#define PNEU_MAX_LIFTS 16

/** A port of such a part: path `path` of its kind's spec, at both levels. */
#define PNEU_LIFT_PORT(name, path, label)                                                   \
  {name, {{PNEU_PF_LIFT, path, 0, PNEU_VIA_SELF}}, {{PNEU_PF_LIFT, path, 0, PNEU_VIA_SELF}}, \
   0, label}
/** Its part descriptor (both levels, any strategy). */
#define PNEU_LIFT_PART(label_, what_, ports_, nports_)                                          \
  {.role = PNEU_PART_VALVE, .label = label_, .levels = PNEU_PART_PROGRAM | PNEU_PART_CIRCUIT,  \
   .proportional = 0, .what = what_, .needs = "", .spools = NULL, .ports = ports_,             \
   .nports = &nports_}

/** What one path of a part is: g = sg·(p(x) - p(y)) - off, u = g/(g + w). x, y: the names of
 * the components (chambers, reservoirs) whose pressures it compares, NULL: the ambient; own:
 * x, y are the ports a, b of the restriction that follows the path (a check valve's own). */
typedef struct pneu_lift_spec {
  const char *x, *y;
  double sg, off, w;
  int own;
} pneu_lift_spec;

/** A part type whose ports are pressure-switched paths: its descriptor, the number of its
 * gas ports it binds (1: a; 2: a and b), and the spec of path `path` of component comp of d. */
typedef struct pneu_lift_kind {
  const pneu_part_desc *desc;
  int nports;
  const char *what[2]; /* what its ports a, b name, for the messages */
  void (*spec)(const pneu_netlist_def *d, int comp, int path, pneu_lift_spec *out);
} pneu_lift_kind;

/** A path of the circuit (pneu_circuit.lift). */
typedef struct pneu_lift {
  int comp, path;   /* its part's component and port */
  int edge;         /* the edge whose own pressures it reads (pneu_lift_spec.own), else -1 */
  int x, y;         /* nodes (-1: the ambient) */
  double sg, off, w;
  int root;
  char name[PNEU_NETLIST_NAME + 16]; /* "PART.PORT" */
} pneu_lift;

/** Discrete state (pneu_modes.lift). */
typedef struct pneu_lift_mode {
  int open[PNEU_MAX_LIFTS];
  int started;
} pneu_lift_mode;

/** The kind of part descriptor pd, NULL if its ports are no pressure-switched paths. */
const pneu_lift_kind *pneu_lift_kind_of(const pneu_part_desc *pd);
/** The opening factor of port `path` of part component comp (PNEU_SIG_LIFT; the circuit
 * numbers it, pneu_lift_init). */
pneu_factor pneu_lift_factor(int comp, int path);
/** Check part component i of d: its gas ports name chambers or reservoirs; no open, volume. */
int pneu_lift_check(const pneu_params *p, const pneu_netlist_def *d, int i, char *why, size_t n,
                    int *port);

struct pneu_circuit;
/** Number the paths the netlist's restrictions follow (after pneu_net_build). */
void pneu_lift_init(struct pneu_circuit *c);
/** Number their indicators from n on; returns the next free one. */
int pneu_lift_alloc_roots(struct pneu_circuit *c, int n);
/** Path k's g at y. */
double pneu_lift_g(const struct pneu_circuit *c, int k, const double *y);
void pneu_lift_roots(const struct pneu_circuit *c, const double *y, double *g);
int pneu_lift_handle(struct pneu_circuit *c, double t, double *y, const int *found,
                     pneu_event *ev, int n);
/** At the start: each path's mode from the sign of its g. */
int pneu_lift_sync(struct pneu_circuit *c, const double *y, int *changed);
void pneu_lift_root_names(const struct pneu_circuit *c, char (*names)[64]);

/* the parts (regulator.c, quickexhaust.c) */
extern const pneu_lift_kind pneu_regulator_kind, pneu_quick_exhaust_kind, pneu_pilot_check_kind;
extern const pneu_part_desc pneu_regulator_part, pneu_quick_exhaust_part, pneu_pilot_check_part;
extern const pneu_param_info pneu_regulator_frag[], pneu_quick_exhaust_frag[],
    pneu_pilot_check_frag[];
extern const size_t pneu_regulator_nfrag, pneu_quick_exhaust_nfrag, pneu_pilot_check_nfrag;

#endif
