/*
 * Directional valves 2/2, 3/2, 5/2 and 5/3 (dirvalve.c: the types, their flow paths and
 * parameters; dirvalve_switch.c: the spool's switching delay and opening lag, its events).
 *
 * A directional valve is a part (parts.h) whose ports are its flow paths ("P_A", "B_S", "P_B",
 * "A_R"): each path is a restriction of the netlist whose "open" names it ("open": "V1.P_A"),
 * with its own flow law and datasheet values (ISO 6358 C and b, or qn, or d and ξ). The valve
 * itself is a spool position s, a state: s in [0, 1] for a two-position valve (0 its rest,
 * 1 actuated), s in [-1, 1] for the 5/3 (0 its centre, +1 position a, -1 position b). Its
 * actuators are bound by its ports a and b: a solenoid to a switching signal (a discrete
 * opening source: "open", a PLC command such as "R2.supply", a named signal), a pilot to the
 * chamber whose pressure switches it.
 */
#ifndef PNEU_CIRCUIT_DIRVALVE_H
#define PNEU_CIRCUIT_DIRVALVE_H

#include <stddef.h>

#include "circuit/netlist.h"
#include "circuit/parts.h"
#include "pneudrive/params.h"

#define PNEU_MAX_DIRVALVES 8
/** Indicators per valve: the delay's timer, the 5/3 spool through its centre, two pilots. */
#define PNEU_DIRVALVE_NROOTS 4

/** A valve's parameters (its fragment, dirvalve.c; an instance's own). */
typedef struct pneu_dirvalve_params {
  int actuation; /* 0 solenoid, 1 pilot (pneu_dirvalve_actuation_names) */
  int ret;       /* 0 spring, 1 detent */
  int centre;    /* 5/3: 0 closed, 1 exhaust, 2 pressure */
  int pad_;
  double delay;   /* [s] switching delay t_d from the actuator's change to the spool's start */
  double tau;     /* [s] first-order time constant T_v of the opening (0: a step) */
  double p_pilot; /* [Pa] pilot: gauge pilot pressure above which the pilot actuates */
} pneu_dirvalve_params;

/** Its discrete state (pneu_modes.dv). */
typedef struct pneu_dirvalve_mode {
  int cmd;     /* the position its actuators command, as last seen: -1, 0, +1 */
  int pending; /* a change of cmd waits for the delay ... */
  double due;  /* [s] ... until this time */
  int target;  /* the position the spool moves to (after the delay) */
  int side;    /* 5/3: the side of its centre the spool is on (-1, 0, +1) */
  int pilot[2]; /* a pilot's pressure above its switching pressure */
  int started; /* the first settle has read the pilots' states */
} pneu_dirvalve_mode;

/** A valve of the circuit (pneu_circuit.dirvalve). */
typedef struct pneu_dirvalve {
  const char *name;
  int comp;         /* its index in the circuit's netlist */
  size_t off;       /* offsetof(pneu_params, its parameters) (its own) */
  int positions;    /* 2 or 3 */
  int nact;         /* actuators: 1 (spring return) or 2 (detent, 5/3) */
  int is;           /* state index of its spool position s */
  pneu_opening_src sol[2]; /* solenoid actuation: the switching signal of each solenoid */
  int pilot_node[2];       /* pilot actuation: the node of each pilot (-1 none) */
  int root[PNEU_DIRVALVE_NROOTS]; /* its indicators (-1: none): the delay's timer, the 5/3's
                                     centre, pilots a and b */
  char state[PNEU_NETLIST_NAME + 4]; /* its state's name "s_NAME" */
} pneu_dirvalve;

/* the enumerations' names, NULL-terminated */
extern const char *const pneu_dirvalve_actuation_names[], *const pneu_dirvalve_return_names[],
    *const pneu_dirvalve_centre_names[];

/* The four types' part descriptors and fragments (dirvalve.c), for the registry's rows. */
extern const pneu_part_desc pneu_valve22_part, pneu_valve32_part, pneu_valve52_part,
    pneu_valve53_part;
extern const pneu_param_info pneu_dirvalve_frag[], pneu_dirvalve53_frag[];
extern const size_t pneu_dirvalve_nfrag, pneu_dirvalve53_nfrag;

/** The opening factor of flow path `path` (0 P_A, 1 B_S, 2 P_B, 3 A_R) of valve component
 * `comp` of d (its centre chooses the 5/3's): a factor PNEU_SIG_VALVE whose state the circuit
 * sets (pneu_dirvalve_init). inv: the port's own invert. */
pneu_factor pneu_dirvalve_factor(const pneu_netlist_def *d, int comp, int path, int inv);

/** 3 for the 5/3's descriptor, 2 for a two-position valve's, 0 for any other part's. */
int pneu_dirvalve_positions(const pneu_part_desc *pd);

struct pneu_comp_type;
/** 1 if part component c (of type t) has no open or volume member: its paths are the
 * restrictions that name its ports; else 0 and why (the valves', the lift parts' check). */
int pneu_part_paths_only(const pneu_component_def *c, const struct pneu_comp_type *t, char *why,
                         size_t n);

/** Check valve component i of d (its part descriptor's check, sources.c): the actuators its
 * ports bind, no gas ports. 1 if fine; else 0, why and *port (0 a, 1 b, 2 params, -1). */
int pneu_dirvalve_check(const pneu_params *p, const pneu_netlist_def *d, int i, char *why,
                        size_t n, int *port);

struct pneu_circuit;
struct pneu_event;
/** Give each valve of the netlist its spool state and its actuators (after pneu_net_build). */
void pneu_dirvalve_init(struct pneu_circuit *c);
/** Number its indicators from n on; returns the next free one. */
int pneu_dirvalve_alloc_roots(struct pneu_circuit *c, int n);
void pneu_dirvalve_rhs(const struct pneu_circuit *c, const double *y, double *ydot);
void pneu_dirvalve_roots(const struct pneu_circuit *c, double t, const double *y, double *g);
/** The timers, centre crossings and pilots found at t. */
int pneu_dirvalve_handle(struct pneu_circuit *c, double t, double *y, const int *found,
                         struct pneu_event *ev, int n);
/** Actuators that changed since the last call: a timer each, or the spool at once. */
int pneu_dirvalve_sync(struct pneu_circuit *c, double t, double *y, struct pneu_event *ev, int n,
                       int *changed);
/** The lag's diagonal of the Jacobian J (n states, row-major). */
void pneu_dirvalve_jacobian(const struct pneu_circuit *c, double *J, int n);
/** The names of valve k's indicators into names[its indicator's index] (64 each). */
void pneu_dirvalve_root_names(const struct pneu_circuit *c, int k, char (*names)[64]);

#endif
