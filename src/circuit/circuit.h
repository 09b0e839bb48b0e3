/*
 * The drive assembled from its components: state vector, derivatives, event indicators, event
 * handling and outputs. Pure functions of (circuit, t, y); the discrete modes live in the
 * circuit and change only in pneu_circuit_handle/pneu_circuit_settle, called by the solver
 * layer at located events. No SUNDIALS types here.
 *
 * Continuous states (program level; circuit level adds the spools; the spring-applied brake
 * adds its piston):
 *   x, v            carriage, eq. (1)
 *   p<chamber>      the netlist's chambers, in its order, eqs. (10)-(16), (19); the parts read
 *                   theirs by role (chamber 1 and 2, the jet sensor's lines, the brake channel,
 *                   the pilot channel: role_ip) or by the chambers their ports name
 *   xs1..4, vs1..4  the spools of the netlist's parts (circuit level), eqs. (17)-(20), spools.c
 *   xt, vt          brake piston (spring-applied brake), eq. (3)
 *   x_NAME, v_NAME  each body of the netlist after the first, eq. (1) (pneu_xbody)
 */
#ifndef PNEU_CIRCUIT_H
#define PNEU_CIRCUIT_H

#include "control/plc.h"
#include "circuit/netlist.h"
#include "circuit/parts.h"
#include "mech/body.h"
#include "pneudrive/gas.h"
#include "pneudrive/params.h"
#include "pneudrive/trace.h"

/* x, v (2) + PNEU_NET_MAX_CHAMBERS pressures and temperatures (32) + four spools (8) + brake
 * piston (2); the indicators: carriage (4), PLC (3), brake (2), spools (8), one per switched
 * edge (at most PNEU_NET_MAX_EDGES) */
#define PNEU_MAX_STATES 192 /* with the lines' cells and faces (line.c; the netlist check bounds it) */
#define PNEU_MAX_ROOTS 64
#define PNEU_MAX_EVENTS_PER_STEP 16

/** Most trace columns beyond the standard ones: two per chamber, then the flows of the edges
 * whose type asks for a column (pneu_edge_ops.flow_column) while the trace has room. */
#define PNEU_CIRCUIT_MAX_EXTRA (PNEU_COL_MAX - PNEU_COL_COUNT)
_Static_assert(2 * PNEU_NET_MAX_CHAMBERS <= PNEU_CIRCUIT_MAX_EXTRA,
               "a trace must hold every chamber column of the largest netlist");

/** pneu_circuit.extra_temp of an edge's flow column, of a spool's position (a spool without a
 * standard column: extra_node its index in spool_def), of a further body's position and speed
 * (extra_node: its index in pneu_circuit.xbody). */
#define PNEU_EXTRA_FLOW 2
#define PNEU_EXTRA_SPOOL 3
#define PNEU_EXTRA_BODY_X 4
#define PNEU_EXTRA_BODY_V 5

/** Event indicators of the carriage's end stops (low, high) and of α (pressure-applied brake). */
#define PNEU_CONTACT_NROOTS 2
#define PNEU_ALPHA_NROOTS 1

/** Most spool bodies a circuit has: the spools its parts declare (parts.h; the article's drive
 * at the circuit level has four); the netlist check bounds them. */
#define PNEU_MAX_SPOOLS 8
/** The spools with a standard trace column (PNEU_COL_XS1 ... PNEU_COL_XS4). */
#define PNEU_STD_SPOOLS 4

/** Most bodies (netlist type "body") of a circuit: the first is the carriage of eq. (1), its
 * states x, v; each further one has its own states x_NAME, v_NAME and indicators. */
#define PNEU_MAX_BODIES 4
/** Event indicators of a further body: stick/slip (2) and its end stops (2). */
#define PNEU_XBODY_NROOTS (PNEU_BODY_NROOTS + PNEU_CONTACT_NROOTS)

/** The chambers the engine's parts read (netbuild.c), each taken by the chamber of its volume
 * law whatever its name (in the article's drive P1, P2, P5, P3, P4, Py). */
typedef enum pneu_role {
  PNEU_ROLE_SIDE1 = 0, /* cylinder.side1: the carriage's +x side (column p1_Pa, G1) */
  PNEU_ROLE_SIDE2,     /* cylinder.side2: its -x side (p2_Pa, G2) */
  PNEU_ROLE_BRAKE,     /* brake.channel: the brake's control channel (p5_Pa) */
  PNEU_ROLE_SENSOR1,   /* sensor.line1: the jet sensor's line 1 (p3_Pa) */
  PNEU_ROLE_SENSOR2,   /* sensor.line2: its line 2 (p4_Pa) */
  PNEU_ROLE_PILOT,     /* sensor.pilot_volume, circuit level: Р3's pilot channel (py_Pa) */
  PNEU_ROLE_COUNT
} pneu_role;

/** A spool of the circuit: one a part of its netlist declares (parts.h, spools.c). */
typedef struct pneu_spool_def {
  const char *part;             /* the owner's component name (lives as long as the netlist) */
  const pneu_part_spool *decl;  /* its declaration in the owner's type */
  const char *who;              /* instance name "PART.NAME": events, description, via */
  const char *xs, *vs;          /* state names (xsN, vsN for a standard column's, else
                                   "xs_PART.NAME") */
  size_t params_off;            /* offsetof(pneu_params, its pneu_spool_params) */
  pneu_spool_drive drive;       /* ELECTRIC: F_em·command; PRESSURE: area·(p_pos - p_neg) */
  pneu_plc_output command;      /* ELECTRIC: the PLC command energising it */
  const char *face[2];          /* PRESSURE: the node names on its faces (+, -); NULL: the
                                   atmosphere */
  int column;                   /* its standard column PNEU_COL_XS1 + k, -1 none */
} pneu_spool_def;

/** The names of a spool (pneu_spool_def's who, xs, vs point here). */
typedef struct pneu_spool_names {
  char who[PNEU_NETLIST_NAME + 24], xs[PNEU_NETLIST_NAME + 28], vs[PNEU_NETLIST_NAME + 28];
} pneu_spool_names;

/** The spools of netlist d at p's level (circuit level: every spool each of its parts
 * declares; none at the program level) into out (at most max), names into names: the ones of
 * a standard column first, in column order (the first part that has a column takes it), then
 * the others in the order of the parts (spools.c). Returns their number, which may exceed max
 * (the check's bound). */
int pneu_spools_list(const pneu_params *p, const pneu_netlist_def *d, pneu_spool_def *out,
                     pneu_spool_names *names, int max);
/** 1 if a spool of d at p's level takes a face by role `role` (pneu_role; -1: the atmosphere),
 * no port of its part naming that face. */
int pneu_spools_need_role(const pneu_params *p, const pneu_netlist_def *d, int role);

/** Indices of the states in y; -1 where the state does not exist at this level. */
typedef struct pneu_layout {
  int n;
  int x, v, xt, vt; /* the chambers' pressures: pneu_circuit.role_ip, the nodes' ch.ip */
  int u; /* spool position of the proportional Р2 (strategies afe, profile), else -1 */
  int xs[PNEU_MAX_SPOOLS], vs[PNEU_MAX_SPOOLS]; /* spool positions and speeds (else -1) */
  int bx[PNEU_MAX_BODIES], bv[PNEU_MAX_BODIES]; /* the bodies' positions and speeds, netlist
                                                   order (bx[0] = x, bv[0] = v; else -1) */
} pneu_layout;

/** Discrete state of the proportional Р2 and its command strategy (propvalve.c). */
typedef struct pneu_prop_mode {
  int dir;       /* ramp direction of the spool: -1, 0, +1 */
  double target; /* [-] position the spool moves to (whole steps; rate: its stop +-1) */
  double speed;  /* [-] the ramp's rate as a fraction of the stepper's maximum (1; rate: |s|) */
  int phase;     /* afe: 0 before F, 1 after; profile: the next table point */
  int moved;     /* the carriage has slipped since the start */
  int braked;    /* the brake was commanded: the strategy is done */
  /* servo: the next sample, the samples taken, the delay line of commands and brake decisions */
  double t_next;
  int samples;
  double q_u[PNEU_SERVO_QUEUE];
  int q_brake[PNEU_SERVO_QUEUE];
} pneu_prop_mode;

/** Discrete state of the on/off valves' timing (valvetiming.c), per PLC output. */
typedef struct pneu_valve_mode {
  int seen[PNEU_PLC_OUT_COUNT];       /* the command as last seen (0 before A) */
  int pending[PNEU_PLC_OUT_COUNT];    /* a command waits for its delay ... */
  double due[PNEU_PLC_OUT_COUNT];     /* [s] ... until this time */
  double target[PNEU_PLC_OUT_COUNT];  /* the opening the valve moves to (after the delay) */
  int dir[PNEU_PLC_OUT_COUNT];        /* a stepper's ramp: -1, 0, +1 */
} pneu_valve_mode;

/** Discrete state. */
typedef struct pneu_modes {
  int carriage;     /* pneu_body_mode */
  int contact;      /* -1 low end stop, +1 high end stop, 0 free */
  int alpha;        /* brake engaged, eq. (1) */
  int piston;       /* brake piston body mode (spring-applied) */
  int xbody[PNEU_MAX_BODIES - 1];   /* the further bodies' modes (pneu_body_mode) ... */
  int xcontact[PNEU_MAX_BODIES - 1]; /* ... and end-stop contacts (-1, 0, +1) */
  int spool[PNEU_MAX_SPOOLS]; /* spool body modes (circuit level) */
  int edge[PNEU_NET_MAX_EDGES]; /* switched edges (check valves): 1 open, 0 closed */
  int stopped;      /* carriage at rest braked */
  pneu_plc plc;
  pneu_prop_mode prop; /* proportional Р2 (strategies afe, profile, rate) */
  pneu_valve_mode valve; /* the on/off valves' delay and lag (valvetiming.c) */
} pneu_modes;

/** An opening u of a restriction (0 shut, 1 nominal) and its gradient: u depends on at most two
 * states, y[j[0]] and y[j[1]] (j = -1: none), with ∂u/∂y_j[k] = d[k]. */
typedef struct pneu_opening {
  double u;
  int j[2];
  double d[2];
} pneu_opening;

/** Everything computed from (t, y) once, shared by derivatives, roots and outputs. Gas values
 * are indexed by the node and edge ids of the circuit's network (netlist.h). */
typedef struct pneu_eval {
  double p[PNEU_NET_MAX_NODES];   /* [Pa] node pressures */
  double T[PNEU_NET_MAX_NODES];   /* [K] node temperatures */
  double sig[PNEU_NET_MAX_NODES]; /* temperature-drop factors σ (-1: unknown, isothermal) */
  double W[PNEU_NET_MAX_NODES];   /* [m³] chamber volumes */
  double dW[PNEU_NET_MAX_NODES];  /* [m³/s] their rates */
  double net[PNEU_NET_MAX_NODES]; /* [kg/s] net mass inflow of each chamber */
  double H[PNEU_NET_MAX_NODES];   /* [kg·K/s] net enthalpy inflow / c_p (energy balance only) */
  double G[PNEU_NET_MAX_EDGES];   /* [kg/s] edge flows, a -> b */
  pneu_opening o[PNEU_NET_MAX_EDGES]; /* the openings the flows used, with their gradients */
  double F;        /* [N] carriage force without friction */
  double F_brake;  /* [N] brake friction force magnitude α·F_т */
  double F_piston; /* [N] brake piston force without friction (spring-applied) */
  double F_spool[PNEU_MAX_SPOOLS]; /* [N] spool forces without friction */
  double F_xbody[PNEU_MAX_BODIES - 1]; /* [N] the further bodies' forces without friction */
} pneu_eval;

/** A body of the netlist after the first (the carriage): eq. (1) for it alone, pushed by the
 * chambers its ports name, on the piston area S, with its own end stops at 0 and the stroke;
 * no brake holds it. */
typedef struct pneu_xbody {
  const char *name;    /* its component's name */
  size_t off;          /* offsetof(pneu_params, its parameters): its own, else its group */
  int ix, iv;          /* its states x_NAME, v_NAME */
  int face_ip[2];      /* pressure states on its faces: port a (+x), port b (-x) */
  pneu_body body;      /* its mass and friction (src/mech/body.c) */
  int root;            /* its first indicator (PNEU_XBODY_NROOTS) */
  char xs[PNEU_NETLIST_NAME + 4], vs[PNEU_NETLIST_NAME + 4]; /* its state names */
} pneu_xbody;

typedef struct pneu_circuit {
  pneu_params p;
  pneu_layout L;
  pneu_modes m;
  pneu_body carriage, piston, spool[PNEU_MAX_SPOOLS];
  int nspools;                          /* spools of this level (its parts', spools.c) */
  pneu_spool_def spool_def[PNEU_MAX_SPOOLS];
  pneu_spool_names spool_names[PNEU_MAX_SPOOLS];
  int col_spool[PNEU_STD_SPOOLS];       /* the spool of standard column XS1 + k, -1 none */
  int spool_face[PNEU_MAX_SPOOLS][2];   /* PRESSURE drive: node ids of its faces (+, -) */
  pneu_net net;     /* the gas network: chambers, reservoirs, restrictions (one edge table) */
  int node_p1, node_p2; /* nodes of the cylinder chambers (outputs G1, G2, T1, T2) */
  int role_ip[PNEU_ROLE_COUNT]; /* the pressure state of each role's chamber, -1 none: the
                                   standard columns p1_Pa ... py_Pa, the initial state */
  int dd_ip[2];     /* the ДД's inputs (pneu_circuit_dd): the jet sensor's lines, by role */
  int face_ip[2];   /* pressure states acting on the carriage body's areas (+x, -x): its
                       netlist ports a, b (P1, P2 without a body component) */
  int brake_ip;     /* pressure state of the brake's chamber: its port a (P5 without one) */
  const char *body_name, *brake_name; /* their component names ("carriage", "brake") */
  size_t body_off, brake_off; /* offsetof(pneu_params, their parameters) in p: the instance's
                                 own, else its group carriage.*, brake.* (body.c, brake.c) */
  int brake_body;   /* the body the brake's pad holds (its port b): 0 the carriage, k + 1 the
                       further body k */
  int nxbodies;     /* the netlist's bodies after the first */
  pneu_xbody xbody[PNEU_MAX_BODIES - 1];
  double S, St;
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
  int root_plc, root_contact, root_alpha, root_piston, root_spool; /* first index, -1 if none */
  int root_edge[PNEU_NET_MAX_EDGES]; /* indicator of a switched edge, -1 if none */
  int nswitched;                     /* the switched edges, in edge order */
  int switched[PNEU_NET_MAX_EDGES];
  int root_prop; /* the proportional Р2's four indicators (ramp end, ±dead band, strategy) */
  /* the on/off valves' timing (valvetiming.c): the opening of PLC output k is the state
   * valve_state[k] (-1: the command itself, instantly); valve_ramp[k]: moved by the stepper */
  int nvalves, valve_out[PNEU_PLC_OUT_COUNT];
  int valve_state[PNEU_PLC_OUT_COUNT], valve_ramp[PNEU_PLC_OUT_COUNT];
  int root_valve; /* two indicators per timed valve (its delay's timer, a ramp's end), -1 */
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

/** The parameters of the circuit's body and brake, read where they are in c->p. */
static inline const pneu_carriage_params *pneu_circuit_body(const pneu_circuit *c) {
  return (const pneu_carriage_params *)(const void *)((const char *)&c->p + c->body_off);
}
static inline const pneu_brake_params *pneu_circuit_brake(const pneu_circuit *c) {
  return (const pneu_brake_params *)(const void *)((const char *)&c->p + c->brake_off);
}
/** The body's parameters to change in place (the FMU's input F_ext). */
static inline pneu_carriage_params *pneu_circuit_body_mut(pneu_circuit *c) {
  return (pneu_carriage_params *)(void *)((char *)&c->p + c->body_off);
}
/** The parameters of further body k (pneu_circuit.xbody). */
static inline const pneu_carriage_params *pneu_circuit_xbody(const pneu_circuit *c, int k) {
  return (const pneu_carriage_params *)(const void *)((const char *)&c->p + c->xbody[k].off);
}

/** The brake's friction α·F_т on body k (0 the carriage, k + 1 further body k): the pad's on
 * the body it holds, 0 on the others. */
static inline double pneu_pad_force(const pneu_circuit *c, const pneu_eval *e, int k) {
  return c->brake_body == k ? e->F_brake : 0.0;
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
 * difference of its two chambers (the jet sensor's lines, P3 - P4), dd[1] the second's gauge
 * pressure (P4 - p_a). */
static inline void pneu_circuit_dd(const pneu_circuit *c, const double *y, double dd[2]) {
  dd[0] = y[c->dd_ip[0]] - y[c->dd_ip[1]];
  dd[1] = y[c->dd_ip[1]] - c->p_amb;
}

/** Shared evaluation. */
void pneu_circuit_eval(const pneu_circuit *c, const double *y, pneu_eval *e);

/** ∂G/∂y of a flow G from port a to port b with partials f at opening o, into the net-inflow
 * gradients ga (-G) and gb (+G); either NULL for a reservoir (jacobian.c). */
void pneu_edge_add_flow_grad(double *ga, double *gb, const pneu_flow_d *f, const pneu_opening *o,
                             pneu_jport a, pneu_jport b);

/** The state index of the pressure of chamber `name` (allocated by pneu_circuit_init). */
int pneu_circuit_pressure_state(const pneu_circuit *c, const char *name);

/** Build the circuit's gas network from its netlist (netbuild.c). */
void pneu_net_build(pneu_circuit *c);

/** Opening of edge k at y: from the PLC commands (program level) or the spools (circuit level),
 * the jet nozzles from their area tables (pneu_circuit_eval stores them in pneu_eval.o). */
pneu_opening pneu_circuit_opening(const pneu_circuit *c, const double *y, int k);

/* The proportional Р2 and its strategies (propvalve.c). */
#define PNEU_PROP_NROOTS 4
/** [1/s] the spool's rate limit r = step_rate·step/stroke. */
double pneu_prop_rate(const pneu_prop_params *pp);
/** u rounded to whole steps, within [-1, 1]. */
double pneu_prop_quantize(const pneu_prop_params *pp, double u);
void pneu_prop_start(pneu_circuit *c, double *y);
void pneu_prop_rhs(const pneu_circuit *c, double *ydot);
void pneu_prop_roots(const pneu_circuit *c, double t, const double *y, double *g);
int pneu_prop_handle(pneu_circuit *c, double t, double *y, const int *found, pneu_event *ev,
                     int n);
int pneu_prop_settle(pneu_circuit *c, double t, double *y, pneu_event *ev, int n, int *changed);

/* The on/off valves' switching delay and opening lag (valvetiming.c). */
#define PNEU_VALVE_NROOTS 2 /* per timed valve */
/** Give every PLC output an edge's opening follows a state of its own if control.valve asks
 * for a delay, a lag or the stepper on Р2 (after pneu_net_build); none otherwise. */
void pneu_valve_timing_init(pneu_circuit *c);
void pneu_valve_timing_rhs(const pneu_circuit *c, const double *y, double *ydot);
void pneu_valve_timing_roots(const pneu_circuit *c, double t, const double *y, double *g);
/** The timers and ramp ends found at t. */
int pneu_valve_timing_handle(pneu_circuit *c, double t, double *y, const int *found,
                             pneu_event *ev, int n);
/** Commands the PLC changed since the last call: a timer each, or the opening at once. */
int pneu_valve_timing_sync(pneu_circuit *c, double t, double *y, pneu_event *ev, int n,
                           int *changed);
/** The lag's diagonal of the Jacobian J (n states, row-major). */
void pneu_valve_timing_jacobian(const pneu_circuit *c, double *J, int n);
/** The name of timed valve state of PLC output k ("open_supply", ...). */
const char *pneu_valve_state_name(int k);

/* Pneumatic lines (line.c): cells are chambers of the network, faces are edges whose flow is a
 * state with its momentum balance. */
/** Add a state (name and unit live as long as the circuit); returns its index. */
int pneu_circuit_add_state(pneu_circuit *c, const char *name, const char *unit, double scale);
/** The parameter group of line component cd (line.NAME or its params), NULL if none. */
const pneu_line_params *pneu_line_params_of(const pneu_params *p, const pneu_component_def *cd);
/** 1 if line i of d runs through the cylinder's body (cylinder.ports = one_end, chamber 2). */
int pneu_line_body_channel(const pneu_params *p, const pneu_netlist_def *d, int i);
/** [m] length of line i of d, with the body's channel; its cells (0: it vanishes) and faces. */
double pneu_line_length(const pneu_params *p, const pneu_netlist_def *d, int i);
int pneu_line_segments(const pneu_params *p, const pneu_netlist_def *d, int i);
int pneu_line_faces(const pneu_params *p, const pneu_netlist_def *d, int i);
/** The node a port name stands for: itself, a line's first cell ("NAME.1", written into buf),
 * or, through a line of length 0, what that line's b is joined to; NULL for a loop of lines. */
const char *pneu_line_resolve(const pneu_params *p, const pneu_netlist_def *d, const char *name,
                              char *buf, size_t size);
/** Node id of a port name (pneu_line_resolve), -1 if none. */
int pneu_line_port_node(const pneu_circuit *c, const char *name);
/** Allocate the states of the lines of c->p.netlist (after the chambers' pressures). */
void pneu_line_states(pneu_circuit *c);
/** Add the lines' cells (chambers) to the network, in the order of pneu_line_states. */
void pneu_line_add_cells(pneu_circuit *c);
/** Add the lines' faces (edges), after every other edge; needs the nodes. */
void pneu_line_add_faces(pneu_circuit *c);
/** The derivatives of the faces' flows: momentum balances, eqs. in line.c. */
void pneu_line_rhs(const pneu_circuit *c, const double *y, const pneu_eval *e, double *ydot);
/** Rows of the faces' flows in the Jacobian J (row-major, n states). */
void pneu_line_jacobian(const pneu_circuit *c, const double *y, const pneu_eval *e, double *J,
                        int n);
/** [m²] wetted wall area of chamber ch at its volume W [m³] (the right-hand side's, already
 * evaluated), for the heat exchange of the energy model. */
double pneu_net_wall_area(const pneu_chamber_def *ch, double W);

#endif
