/*
 * The circuit itself: the drive assembled from its components (pneu_circuit), built once per
 * parameter set in place (pneu_circuit_init) and passed by pointer, and its functions of
 * (circuit, t, y): derivatives, event indicators, event handling and outputs (circuit.c). Pure
 * functions of (circuit, t, y); the discrete modes live in the circuit and change only in
 * pneu_circuit_handle/pneu_circuit_settle, called by the solver layer at located events. No
 * SUNDIALS types here.
 */
#ifndef PNEU_CIRCUIT_DRIVE_H
#define PNEU_CIRCUIT_DRIVE_H

#include <stddef.h>

#include "circuit/dirvalve.h"
#include "circuit/eval.h"
#include "circuit/lift.h"
#include "circuit/layout.h"
#include "circuit/modes.h"
#include "circuit/netlist.h"
#include "circuit/signals.h"
#include "circuit/spools.h"
#include "control/plc.h"
#include "mech/body.h"
#include "pneudrive/params.h"
#include "pneudrive/status.h"
#include "pneudrive/trace.h"

/** Most trace columns beyond the standard ones: two per chamber, then the flows of the edges
 * whose type asks for a column (pneu_edge_ops.flow_column) while the trace has room. */
#define PNEU_CIRCUIT_MAX_EXTRA (PNEU_COL_MAX - PNEU_COL_COUNT)
_Static_assert(2 * PNEU_NET_MAX_CHAMBERS <= PNEU_CIRCUIT_MAX_EXTRA,
               "a trace must hold every chamber column of the largest netlist");

/** pneu_circuit.extra_temp of an edge's flow column, of a spool's position (a spool without a
 * standard column: extra_node its index in spool_def), of a further body's position and speed
 * (extra_node: its index in pneu_circuit.body). */
#define PNEU_EXTRA_FLOW 2
#define PNEU_EXTRA_SPOOL 3
#define PNEU_EXTRA_BODY_X 4
#define PNEU_EXTRA_BODY_V 5
#define PNEU_EXTRA_BRAKE_F 6  /* a further brake's force (extra_node: its index in brake) */
#define PNEU_EXTRA_BRAKE_XT 7 /* a further spring-applied brake's piston position */
#define PNEU_EXTRA_VALVE 8 /* a directional valve's spool position s_NAME (extra_node: its index) */
#define PNEU_EXTRA_SIGNAL 9   /* a named signal's value (extra_node: its index, signals.h) */

/** A brake of the netlist (type "brake", ПЦ2/ПЦ3, eqs. 1-3): driven by the chamber its port a
 * names, its pad holding the body its port b names. The netlist's first is the article's (its
 * events and indicators say "brake", its piston's states xt, vt, its columns F_brake_N, xt_m);
 * a drive without a brake component has that one implicitly, on the role's brake channel with
 * the group brake.*. */
typedef struct pneu_cbrake {
  const char *name;  /* its component's name ("brake" for the implicit one) */
  const char *who;   /* its name in events and indicator names ("brake" for the first) */
  size_t off;        /* offsetof(pneu_params, its parameters): its own, else its group */
  int ip;            /* the pressure state of its channel (port a) */
  int body;          /* the body its pad holds (port b), an index in pneu_circuit.body */
  double St;         /* [m^2] its piston area π D_т²/4 */
  int ix, iv;        /* spring-applied: its piston's states (else -1) */
  pneu_body piston;  /* spring-applied: its piston, eq. (3) */
  int root;          /* its indicators: α's (pressure-applied, 1) or its piston's (spring, 2) */
  char xs[PNEU_NETLIST_NAME + 4], vs[PNEU_NETLIST_NAME + 4]; /* its piston's state names */
} pneu_cbrake;

/** A body's own parameters (its instance's "params", in pneu_own_params): the carriage.* rows,
 * then its cylinder. A geometry value of 0 takes the drive's cylinder.* (bore, stroke, x01,
 * x02: the article's instance's names); rod 0 is rodless (two equal areas). */
typedef struct pneu_body_own {
  pneu_carriage_params carriage;
  double bore;   /* [m] piston diameter D, A_a = π D²/4 (0: cylinder.bore) */
  double rod;    /* [m] rod diameter d on the port-b side, A_b = π (D² - d²)/4 (0: none) */
  double stroke; /* [m] stroke L, its high end stop (0: cylinder.stroke) */
  double x01;    /* [m] dead length of its side 1, W_a = A_a (x + x01) (0: cylinder.x01) */
  double x02;    /* [m] dead length of its side 2, W_b = A_b (L - x + x02) (0: cylinder.x02) */
} pneu_body_own;
_Static_assert(sizeof(pneu_body_own) <= sizeof(pneu_own_params), "a body's own fits the union");

/** The cylinder a body moves in: its two piston areas, stroke and dead lengths. */
typedef struct pneu_body_cyl {
  double bore, rod;   /* [m] */
  double Sa, Sb;      /* [m^2] the areas of its faces a (+x) and b (-x) */
  double stroke;      /* [m] */
  double x01, x02;    /* [m] */
} pneu_body_cyl;

/** The cylinder of the k-th body of netlist d (netlist order; k = 0 without a body component
 * the implicit carriage): its own geometry where it carries one, else the drive's cylinder.*
 * (body.c). */
pneu_body_cyl pneu_body_cylinder(const pneu_params *p, const pneu_netlist_def *d, int k);

/** The index among d's brakes (netlist order) of the brake whose channel is volume vol:
 * "brake.channel" the first's (the article's), "NAME.channel" further brake NAME's; -1 if none
 * (brake.c). */
int pneu_brake_channel_of(const pneu_netlist_def *d, const char *vol);
/** The parameters of the k-th brake of netlist d of p: its own, else its group (brake.c). */
const pneu_brake_params *pneu_brake_params_of(const pneu_params *p, const pneu_netlist_def *d,
                                              int k);

/** The index among d's bodies (netlist order) of component `name`, -1 if it is none (body.c). */
int pneu_body_index(const pneu_netlist_def *d, const char *name);
/** The body a part reading one (the PLC's x and v, the jet sensor's nozzles) follows: the one
 * its port a names, the first (0) without one (body.c). i: the part's index in d, -1 an
 * implicit part. */
int pneu_part_body(const pneu_netlist_def *d, int i);

/** The body the netlist's controller reads (its port a), 0 (the first) without one (body.c):
 * pneu_circuit.ctl, and the body whose cylinder's sides are the roles chamber 1 and 2. */
int pneu_netlist_ctl_body(const pneu_netlist_def *d);

/** A body of the netlist (type "body"), eq. (1) for it alone: pushed by the chambers its ports
 * name, on its piston areas, with its own end stops at 0 and its stroke. The netlist's first is
 * the carriage of the article (its states x, v lead the state vector, its name in the event log
 * and the indicators "carriage"); a drive without a body component has that one implicitly,
 * between the roles' chambers 1 and 2 with the group carriage.*. */
typedef struct pneu_cbody {
  const char *name;    /* its component's name ("carriage" for the implicit one) */
  const char *who;     /* its name in events and indicator names ("carriage" for the first) */
  size_t off;          /* offsetof(pneu_params, its parameters): its own, else its group */
  int ix, iv;          /* its states: x, v for the first, x_NAME, v_NAME for the others */
  int face_ip[2];      /* pressure states on its faces: port a (+x), port b (-x) */
  pneu_body body;      /* its mass and friction (src/mech/body.c) */
  int root;            /* its stick/slip indicators (PNEU_BODY_NROOTS) ... */
  int root_stop;       /* ... and its end stops' (PNEU_CONTACT_NROOTS) */
  double S, Sb;        /* [m^2] its piston areas on faces a (+x) and b (-x) */
  double stroke;       /* [m] its stroke (the high end stop) */
  char xs[PNEU_NETLIST_NAME + 4], vs[PNEU_NETLIST_NAME + 4]; /* its state names */
} pneu_cbody;

typedef struct pneu_circuit {
  pneu_params p;
  pneu_layout L;
  pneu_modes m;
  pneu_body spool[PNEU_MAX_SPOOLS];
  int nspools;                          /* spools of this level (its parts', spools.c) */
  pneu_spool_def spool_def[PNEU_MAX_SPOOLS];
  pneu_spool_names spool_names[PNEU_MAX_SPOOLS];
  int col_spool[PNEU_STD_SPOOLS];       /* the spool of standard column XS1 + k, -1 none */
  int spool_face[PNEU_MAX_SPOOLS][2];   /* PRESSURE drive: node ids of its faces (+, -) */
  pneu_net net;     /* the gas network: chambers, reservoirs, restrictions (one edge table) */
  int node_p1, node_p2; /* nodes of the cylinder chambers (outputs G1, G2, T1, T2) */
  int role_ip[PNEU_ROLE_COUNT]; /* the pressure state of each role's chamber, -1 none: the
                                   standard columns p1_Pa ... py_Pa, the initial state */
  int dd_ip[2];     /* the ДД's inputs (pneu_circuit_dd): the chambers its ports name */
  int nbrakes;      /* the netlist's brakes (at least the implicit one), netlist order */
  pneu_cbrake brake[PNEU_MAX_BRAKES];
  int nbodies;      /* the netlist's bodies (at least the implicit carriage), netlist order */
  int ctl;          /* the body the controller reads (its port a; the first without one): the
                       PLC's x, v, the end of the cycle, the result's positions, the stepper's
                       and the plant's x, v, at rest, end stop */
  pneu_cbody body[PNEU_MAX_BODIES];
  double p_amb;     /* [Pa] the drive's ambient p_a: its atmosphere's pressure (reservoir.c;
                       gas.p_atm if the netlist has none) */
  int node_amb;     /* node of the atmosphere, -1 if none */
  double T_atm_ad;  /* [K] pneu_gas_temperature(p_a), cached (program level: P_y = p_a) */
  int ncol_edges;   /* the edges whose flows make the columns G1 and G2, in edge order */
  int col_edge[PNEU_NET_MAX_EDGES];
  double scale[PNEU_MAX_STATES]; /* typical magnitude of each state, for absolute tolerances */
  const char *state_name[PNEU_MAX_STATES];
  const char *state_unit[PNEU_MAX_STATES];
  int nroots;
  int root_plc, root_spool; /* first index, -1 if none */
  int root_edge[PNEU_NET_MAX_EDGES]; /* indicator of a switched edge, -1 if none */
  int nswitched;                     /* the switched edges, in edge order */
  int switched[PNEU_NET_MAX_EDGES];
  int root_prop; /* the proportional Р2's four indicators (ramp end, ±dead band, strategy) */
  /* the on/off valves' timing (valvetiming.c): the opening of PLC output k is the state
   * valve_state[k] (-1: the command itself, instantly); valve_ramp[k]: moved by the stepper */
  int nvalves, valve_out[PNEU_PLC_OUT_COUNT];
  int valve_state[PNEU_PLC_OUT_COUNT], valve_ramp[PNEU_PLC_OUT_COUNT];
  int root_valve; /* two indicators per timed valve (its delay's timer, a ramp's end), -1 */
  int ndirvalves;   /* the netlist's directional valves (dirvalve.h), their spools' states */
  pneu_dirvalve dirvalve[PNEU_MAX_DIRVALVES];
  int nlifts;       /* the pressure-switched paths (lift.h: regulators, quick exhausts) */
  pneu_lift lift[PNEU_MAX_LIFTS];
  pneu_signals sig; /* the named signals, their sources and the parts' bindings (signals.h);
                       their indicators come last (sig.src[k].root) */
  char state_buf[PNEU_NET_MAX_CHAMBERS][3][PNEU_NETLIST_NAME + 16]; /* p and T state names,
                                                                       chamber name (a line's
                                                                       cell: "NAME.i") */
  char face_buf[PNEU_NET_MAX_EDGES][2][PNEU_NETLIST_NAME + 16]; /* a line's faces: flow state
                                                                  name "qNAME.j", edge name */
  int nfaces;       /* faces of the lines: their flow states follow the chambers' pressures */
  int state_ip[PNEU_NET_MAX_CHAMBERS]; /* their pressure states */
  /* trace columns beyond the standard ones, derived from the netlist's chambers: the pressure
   * (and, with the energy balance, the temperature) of each chamber without a standard column */
  int ncols;                             /* PNEU_COL_COUNT + nextra */
  int nextra;
  int extra_node[PNEU_CIRCUIT_MAX_EXTRA]; /* its node (PNEU_EXTRA_FLOW: its edge) */
  int extra_temp[PNEU_CIRCUIT_MAX_EXTRA]; /* 1: the temperature, 0: the pressure,
                                             PNEU_EXTRA_FLOW: an edge's flow,
                                             PNEU_EXTRA_SPOOL: a spool's position */
} pneu_circuit;

/** The parameters of body k (pneu_circuit.body), read where they are in c->p. */
static inline const pneu_carriage_params *pneu_circuit_bodyp(const pneu_circuit *c, int k) {
  return (const pneu_carriage_params *)(const void *)((const char *)&c->p + c->body[k].off);
}
/** The parameters of the body the controller reads (pneu_circuit.ctl: the carriage, the first
 * body unless the PLC's port a names another) and of the first brake. */
static inline const pneu_carriage_params *pneu_circuit_body(const pneu_circuit *c) {
  return pneu_circuit_bodyp(c, c->ctl);
}
static inline const pneu_brake_params *pneu_circuit_brakep(const pneu_circuit *c, int k) {
  return (const pneu_brake_params *)(const void *)((const char *)&c->p + c->brake[k].off);
}
static inline const pneu_brake_params *pneu_circuit_brake(const pneu_circuit *c) {
  return pneu_circuit_brakep(c, 0);
}
/** The controlled body's parameters to change in place (the FMU's input F_ext). */
static inline pneu_carriage_params *pneu_circuit_body_mut(pneu_circuit *c) {
  return (pneu_carriage_params *)(void *)((char *)&c->p + c->body[c->ctl].off);
}

/** The states of the controlled body's position and speed (pneu_circuit.ctl). */
static inline int pneu_circuit_cx(const pneu_circuit *c) { return c->body[c->ctl].ix; }
static inline int pneu_circuit_cv(const pneu_circuit *c) { return c->body[c->ctl].iv; }

/** [N] the pressure force on body b at y, A_a·p_a - A_b·p_b, written S_a·(p_a - p_b) +
 * (S_a - S_b)·p_b so that two equal areas give the article's S·(P1 - P2) to the last bit. */
static inline double pneu_cbody_pressure_force(const pneu_cbody *b, const double *y) {
  const double pa = y[b->face_ip[0]], pb = y[b->face_ip[1]];
  return b->S * (pa - pb) + (b->S - b->Sb) * pb;
}

/** The brakes' friction α·F_т on body k: the pads' that hold it, 0 if none does. */
static inline double pneu_pad_force(const pneu_circuit *c, const pneu_eval *e, int k) {
  double F = 0.0;
  for (int j = 0; j < c->nbrakes; ++j)
    if (c->brake[j].body == k) F += e->F_brake[j];
  return F;
}

/** The index in d of the chamber of role r (p: the level), -1 if none. */
int pneu_role_chamber(const pneu_params *p, const pneu_netlist_def *d, pneu_role r);

/** Check the names netlist d makes in the circuit built from p with it (names.c): its states
 * (FMI variables) unique, its trace columns unique (none a standard one but by its role). On
 * failure *bad is the index of the component to blame. */
pneu_status pneu_netlist_check_names(const pneu_params *p, const pneu_netlist_def *d,
                                     pneu_error *err, int *bad);

/** Derive constants and the layout from validated parameters. */
void pneu_circuit_init(pneu_circuit *c, const pneu_params *p);

/** Initial state y (length L.n) and modes; settles the initial modes. */
void pneu_circuit_initial(pneu_circuit *c, double *y);

/** Derivatives. */
void pneu_circuit_rhs(const pneu_circuit *c, double t, const double *y, double *ydot);

/** Event indicators g[0..nroots-1]. */
void pneu_circuit_roots(const pneu_circuit *c, double t, const double *y, double *g);

/**
 * Apply the located crossings (rootsfound[i] = +1 rising, -1 falling, 0 none) at (t, y): change
 * modes, possibly project y (speeds to 0 on sticking), then settle. Writes up to
 * PNEU_MAX_EVENTS_PER_STEP events; returns their number.
 */
int pneu_circuit_handle(pneu_circuit *c, double t, double *y, const int *rootsfound,
                        pneu_event *events);

/**
 * Make the modes consistent with (t, y): bodies held against a force beyond breakaway start to
 * slip, contacts and α follow the state, thresholds already crossed fire. Writes events; returns
 * their number.
 */
int pneu_circuit_settle(pneu_circuit *c, double t, double *y, pneu_event *events, int nev);

/** One trace row (c->ncols values: the standard columns, then the netlist's extra ones). */
void pneu_circuit_output(const pneu_circuit *c, double t, const double *y, double *row);

/** The air balance at y: [kg/s] the mass flow drawn from the supply P_м (node 0) and the flow
 * into the atmosphere (node 1), and [kg] the gas held in all the chambers, Σ p·W/(R·T). */
void pneu_circuit_air(const pneu_circuit *c, const double *y, double *g_supply, double *g_atm,
                      double *m_gas);

/** [kg] the gas in chamber node `node` at y, p·W/(R·T) (0 for a reservoir or node < 0). */
double pneu_circuit_chamber_mass(const pneu_circuit *c, const double *y, int node);
/** [kg] the supply air of the return stroke after a cycle ending at y (cycleair.c): chamber 2
 * filled to p_м at T_м at x_init, less what it holds at y (0 if it holds more). */
double pneu_circuit_return_air(const pneu_circuit *c, const double *y);

/** The trace columns of the circuit (c->ncols entries into out), derived from its netlist: the
 * standard columns (PNEU_COL_*), then for each chamber without a standard column its pressure
 * "p<name>_Pa" and, with the energy balance, its temperature "T<name>_K" (pneu_column_derive).
 * Returns the number written. */
int pneu_circuit_columns(const pneu_circuit *c, pneu_column_info *out, int max);

/** The ДД pressure sensor's readings at y (the PLC's inputs at the circuit level): dd[0] the
 * difference of the chambers its ports a and b name (the article's jet sensor lines, P3 - P4),
 * dd[1] the second's gauge pressure (P4 - p_a). */
static inline void pneu_circuit_dd(const pneu_circuit *c, const double *y, double dd[2]) {
  dd[0] = y[c->dd_ip[0]] - y[c->dd_ip[1]];
  dd[1] = y[c->dd_ip[1]] - c->p_amb;
}

/** Append an event of kind at (t, y) to ev[n] (at most PNEU_MAX_EVENTS_PER_STEP); the count. */
int pneu_circuit_push_event(pneu_event *ev, int n, double t, const double *y,
                            const pneu_circuit *c, pneu_event_kind kind, const char *what);

/** Shared evaluation. */
void pneu_circuit_eval(const pneu_circuit *c, const double *y, pneu_eval *e);

/** The state index of the pressure of chamber `name` (allocated by pneu_circuit_init). */
int pneu_circuit_pressure_state(const pneu_circuit *c, const char *name);

/** Build the circuit's gas network from its netlist (netbuild.c). */
void pneu_net_build(pneu_circuit *c);

/** Opening of edge k at y: from the PLC commands (program level) or the spools (circuit level),
 * the jet nozzles from their area tables (pneu_circuit_eval stores them in pneu_eval.o). */
pneu_opening pneu_circuit_opening(const pneu_circuit *c, const double *y, int k);

#endif
