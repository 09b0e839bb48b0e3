/*
 * The drive's gas network as data (issue 10): nodes (reservoirs and chambers with a volume law)
 * and edges (restrictions with a flow law and an opening source), created at run time from
 * plain definition structs, referenced by small integer ids. ONE edge table serves the
 * right-hand side (circuit.c, pneu_net_flows and pneu_net_chamber_rates) and the Jacobian
 * (jacobian.c): the topology is written once, by the builder (netbuild.c).
 *
 * A node is either a reservoir (fixed pressure and temperature: the supply P_м, T_м and the
 * atmosphere p_a) or a chamber whose pressure (and, with the energy balance, temperature) is a
 * state. A chamber's volume law is one of
 *   FIXED    W = W0                                        (jet sensor lines, pilot channel)
 *   SIDE_LO  W = A·(x + x0),        dW/dt =  A·v           (chamber 1, eq. 12)
 *   SIDE_HI  W = A·(L - x + x0),    dW/dt = -A·v           (chamber 2, eq. 13)
 *   PLUNGER  W = W0 + A·x,          dW/dt =  A·v           (control channel with the brake
 *                                                           pistons, eqs. 2-3, 16)
 * with x, v the states of the body that moves the wall.
 * An edge carries the mass flow G (eqs. 12-16, src/gas/flow.c) from node a to node b through a
 * restriction of the parameter table at an opening u made of at most two factors, each a
 * signal s or its complement 1 - s: a PLC output (0/1), a spool position x_s/stroke, or an
 * area table of the carriage position f(x)/f_nominal.
 */
#ifndef PNEU_CIRCUIT_NETLIST_H
#define PNEU_CIRCUIT_NETLIST_H

#include <stddef.h>

#include "control/plc.h" /* pneu_plc_output: the PLC valve commands an opening can follow */
#include "pneudrive/params.h"
#include "pneudrive/status.h"

/* chambers, reservoirs and restrictions, with the cells and faces of the lines (line.c) */
#define PNEU_NET_MAX_CHAMBERS 64
#define PNEU_NET_MAX_RESERVOIRS 8
#define PNEU_NET_MAX_NODES (PNEU_NET_MAX_CHAMBERS + PNEU_NET_MAX_RESERVOIRS)
#define PNEU_NET_MAX_EDGES 128

struct pneu_circuit;
struct pneu_eval;
struct pneu_edge_def;

/** A port of an edge for the Jacobian: a chamber's pressure state (index i, p, T, dT/dp) or a
 * reservoir (i = -1). */
typedef struct pneu_jport {
  int i;
  double p, T, dT;
} pneu_jport;

/** What a restriction-like component type computes (one source file per type: restriction.c,
 * checkvalve.c). k is the edge's id, e the evaluation at y (node states, openings). */
typedef struct pneu_edge_ops {
  /** [kg/s] mass flow from port a to port b. */
  double (*flow)(const struct pneu_circuit *c, const struct pneu_edge_def *ed, int k,
                 const struct pneu_eval *e);
  /** Add ∂G/∂y to the net-inflow gradients of the chambers at a (-) and b (+); ga or gb is
   * NULL for a reservoir. */
  void (*grad)(const struct pneu_circuit *c, const struct pneu_edge_def *ed, int k,
               const struct pneu_eval *e, pneu_jport pa, pneu_jport pb, double *ga, double *gb);
  /** Event indicator of the component's switch (NULL: none), from the pressures of its ports;
   * its mode is pneu_modes.edge[k] (0 closed, 1 open: follows the indicator's sign). */
  double (*indicator)(const struct pneu_circuit *c, const struct pneu_edge_def *ed, double pa,
                      double pb);
  /** 1: the edge's flow is a state of its own, y[ed->face.iq] (a line's face, line.c): flow is
   * not called, the circuit reads the state, and pneu_line_rhs gives its derivative. */
  int flow_is_state;
  /** With an indicator: what switches, for the events ("dr1: check valve opened") and the
   * indicators' names. */
  const char *switch_name;
  /** The flow laws of its parameter group: offsets of its pneu_restriction parts inside the
   * group (a datasheet nominal flow qn > 0 sets each part's C, ISO 6358; circuit.c). */
  int nparts;
  size_t part[2];
  /** 1: each instance's mass flow a -> b is a trace column of its own, "G_<name>_kg_s" (CSV,
   * MAT, the FMU's outputs) and an input register of the plant (docs/extending.md). */
  int flow_column;
} pneu_edge_ops;

extern const pneu_edge_ops pneu_restriction_ops;   /* restriction.c */
extern const pneu_edge_ops pneu_check_throttle_ops; /* checkvalve.c */
extern const pneu_edge_ops pneu_line_face_ops;      /* line.c */
extern const pneu_edge_ops pneu_relief_ops;         /* relief.c */
/* The lift u = g / (g + p_cr) of a poppet cracking at p_cr, at g past cracking (0 if g <= 0),
 * and du/dg (checkvalve.c: the check valve's and the relief valve's, assumed). */
double pneu_poppet_lift(double g, double p_cr, double *du);


typedef enum pneu_node_kind { PNEU_NODE_RESERVOIR = 0, PNEU_NODE_CHAMBER = 1 } pneu_node_kind;

typedef enum pneu_volume_law {
  PNEU_VOL_FIXED = 0,
  PNEU_VOL_SIDE_LO = 1,
  PNEU_VOL_SIDE_HI = 2,
  PNEU_VOL_PLUNGER = 3
} pneu_volume_law;

/** Signals an opening factor can follow. */
typedef enum pneu_signal_kind {
  PNEU_SIG_ONE = 0,   /* constant 1 */
  PNEU_SIG_PLC = 1,   /* a PLC valve command (pneu_plc_output), 0 or 1 */
  PNEU_SIG_SPOOL = 2, /* a spool body's position over its stroke */
  PNEU_SIG_TABLE = 3, /* an area table of the carriage position over a nominal area */
  PNEU_SIG_PROP = 4,  /* a port of the proportional Р2: the opening of spool position u */
  PNEU_SIG_VALVE = 5, /* a directional valve's path (dirvalve.c): its spool s (scale 0), or the
                         side a (scale +1) or b (scale -1) of a 5/3's spool; arg: the valve */
  PNEU_SIG_LIFT = 6,  /* a pressure-switched path (lift.h): arg the circuit's path */
  PNEU_SIG_SIGNAL = 7 /* a named signal (signals.h) arg, its value clamped to 0 .. 1 */
} pneu_signal_kind;

/** One factor of an opening: s or 1 - s. */
typedef struct pneu_factor {
  pneu_signal_kind kind;
  int invert;       /* 1: the factor is 1 - s; PROP: the port opens for u < 0 (else u > 0) */
  int arg;          /* PLC output, the state index of the spool position, or the signal */
  size_t plc_off;   /* PLC: offsetof(pneu_plc, the command) */
  double scale;     /* SPOOL: the stroke [m]; TABLE: the nominal area [m²]; PROP: dead band */
  size_t table_off; /* TABLE: offsetof(pneu_params, the table) */
  int ix;           /* TABLE: state index of the carriage position */
} pneu_factor;

/** An opening source: the product of nf (0..2) factors; nf = 0 is a constant 0 (shut). */
typedef struct pneu_opening_src {
  int nf;
  pneu_factor f[2];
} pneu_opening_src;

/** Definition of a chamber (Box2D-style: fill, then pneu_net_add_chamber copies it). */
typedef struct pneu_chamber_def {
  const char *name;    /* component name */
  pneu_volume_law law; /* volume law */
  double W0;           /* [m³] FIXED volume; PLUNGER volume at x = 0 */
  double area;         /* [m²] SIDE_*: piston area; PLUNGER: total plunger area */
  double x0;           /* [m] SIDE_*: dead length */
  double length;       /* [m] SIDE_HI: stroke */
  int ix, iv;          /* state indices of the wall's body position and speed (-1: none) */
  int ip;              /* state index of the pressure */
  double A_wall;       /* [m²] wetted wall area for heat exchange (a line's cell: π d Δ), 0:
                          from the volume law (pneu_net_wall_area, line.c) */
} pneu_chamber_def;

/** A face of a line (line.c): the momentum balance of the gas between two nodes. */
typedef struct pneu_line_face {
  int iq;        /* state index of its mass flow [kg/s] */
  double area;   /* [m²] flow area A = π d²/4 */
  double length; /* [m] length of the gas column it accelerates */
  double d;      /* [m] inner diameter */
  double rr;     /* [-] relative roughness ε/d */
} pneu_line_face;

/** Definition of a restriction between nodes a and b. */
typedef struct pneu_edge_def {
  const char *name;      /* component name, e.g. "supply" */
  const char *type;      /* component type, e.g. "restriction", "check_throttle" */
  const pneu_edge_ops *ops; /* its flow, partials and indicator */
  size_t restriction_off; /* offsetof(pneu_params, the component's parameter group): a
                            pneu_restriction, or a type's struct starting with one */
  int a, b;              /* node ids: the flow G > 0 goes from a to b */
  pneu_opening_src open; /* opening source */
  const char *via[2];    /* names of the components that set the opening (distributor, spool,
                            sensor, plc), for the description; NULL: none */
  int column;            /* the trace column its flow adds to, PNEU_COL_G1 or PNEU_COL_G2, or is
                            subtracted from (-PNEU_COL_G1, -PNEU_COL_G2: a line's face whose
                            positive flow goes the other way, line.c); 0: none */
  pneu_line_face face;   /* a line's face (ops->flow_is_state) */
} pneu_edge_def;

typedef struct pneu_node {
  const char *name;
  pneu_node_kind kind;
  double p, T, sig;    /* reservoir: fixed pressure, temperature, σ = (p/p_м)^((k-1)/(2k)) */
  pneu_chamber_def ch; /* chamber: its definition */
  int iT;              /* chamber: state index of the temperature (energy balance), else -1 */
} pneu_node;

typedef pneu_edge_def pneu_edge;

/** The gas network. Plain data: may be copied. */
typedef struct pneu_net {
  int nnodes, nedges;
  pneu_node node[PNEU_NET_MAX_NODES];
  pneu_edge edge[PNEU_NET_MAX_EDGES];
} pneu_net;

/** The article's drive (docs/model.md, "The article's drive as data"): the complete reference
 * netlist (reservoirs, chambers, restrictions and parts) of a level (PNEU_LEVEL_*) or, if
 * proportional, of the proportional Р2's strategies. The engine knows none of its names: it is
 * data, data/netlist/{program,circuit,proportional}.json, compiled into the core library and
 * read once by the loader's own netlist reader in the parameter layer (src/io/reference.c; the
 * one function the engine takes from that layer). NULL if the data does not read (a defect of
 * the build; pneu_netlist_article_error says why). Thread-safe; lives as long as the program. */
const pneu_netlist_def *pneu_netlist_article(int level, int proportional);
/** Why pneu_netlist_article(level, proportional) is NULL ("" if it is not). */
const char *pneu_netlist_article_error(int level, int proportional);
/** Fill out with a copy of the article's netlist of a level, of its on/off strategies (n = 0 if
 * it does not read). */
void pneu_netlist_reference(int level, pneu_netlist_def *out);
/** Fill out with a copy of the article's netlist of the proportional Р2 (strategies afe,
 * profile, rate, servo): the program level's, with supply, drain_fast, drain_slow replaced by
 * the ports of the proportional valve. */
void pneu_netlist_reference_prop(pneu_netlist_def *out);

/** Check a netlist against the parameter table and the level: names, types, ports, volumes,
 * parameter groups, opening sources. On failure *bad is the component's index (-1: none) and
 * *bad_port the port (0 a, 1 b, 2 open, volume, or a body's or brake's params, -1 the
 * component). */
pneu_status pneu_netlist_check(const pneu_params *p, const pneu_netlist_def *d, pneu_error *err,
                               int *bad, int *bad_port);
/** Index of the component called name in d, -1 if none. */
int pneu_net_def_find(const pneu_netlist_def *d, const char *name);

/** A reservoir's values (reservoir.c): absolute pressure and temperature. */
typedef struct pneu_reservoir {
  double p; /* [Pa abs] */
  double T; /* [K] */
} pneu_reservoir;
/** The values of reservoir component c (its own, else the drive's); zeros if c is none. */
pneu_reservoir pneu_reservoir_of(const pneu_params *p, const pneu_component_def *c);
/** A reservoir's temperature-drop factor σ = (p/p_м)^((k-1)/(2k)) at pressure p. */
double pneu_reservoir_sigma(const pneu_gas *gas, double p);
/** The index in d of its atmosphere (the reservoir that is the drive's ambient), -1 if none. */
int pneu_netlist_ambient(const pneu_netlist_def *d);
/** The compatibility rule (reservoir.c): the article's reservoirs (pneu_netlist_article) that
 * a netlist joins without declaring them, added first; returns how many (-1: no room, d
 * unchanged).
 * pneu_netlist_compat_count: how many it would add. */
int pneu_netlist_compat(pneu_netlist_def *d);
int pneu_netlist_compat_count(const pneu_netlist_def *d);

/** Add a reservoir; returns its node id (-1 if full). */
int pneu_net_add_reservoir(pneu_net *n, const char *name, double p, double T, double sig);
/** Add a chamber (def copied); returns its node id (-1 if full). */
int pneu_net_add_chamber(pneu_net *n, const pneu_chamber_def *def);
/** Add a restriction (def copied); returns its edge id (-1 if full). */
int pneu_net_add_edge(pneu_net *n, const pneu_edge_def *def);
/** Node id of a name, -1 if none. */
int pneu_net_find_node(const pneu_net *n, const char *name);
/** Edge id of a name, -1 if none. */
int pneu_net_find_edge(const pneu_net *n, const char *name);

/** The restriction of edge e inside parameters p. */
static inline const pneu_restriction *pneu_net_restriction(const pneu_params *p,
                                                           const pneu_edge *e) {
  return (const pneu_restriction *)(const void *)((const char *)p + e->restriction_off);
}

/** Volume and its rate of a chamber at y. */
static inline void pneu_net_volume(const pneu_chamber_def *ch, const double *y, double *W,
                                   double *dW) {
  switch (ch->law) {
    case PNEU_VOL_SIDE_LO:
      *W = ch->area * (y[ch->ix] + ch->x0);
      *dW = ch->area * y[ch->iv];
      return;
    case PNEU_VOL_SIDE_HI:
      *W = ch->area * (ch->length - y[ch->ix] + ch->x0);
      *dW = -ch->area * y[ch->iv];
      return;
    case PNEU_VOL_PLUNGER:
      *W = ch->W0 + ch->area * y[ch->ix];
      *dW = ch->area * y[ch->iv];
      return;
    case PNEU_VOL_FIXED:
    default:
      *W = ch->W0;
      *dW = 0.0;
      return;
  }
}

/** ∂W/∂x of a chamber's volume law (with respect to y[ch->ix]). */
double pneu_net_dW_dx(const pneu_chamber_def *ch);

/** Factor constructors. */
pneu_factor pneu_factor_plc(pneu_plc_output out, int invert);
pneu_factor pneu_factor_spool(int ix, double stroke, int invert);
pneu_factor pneu_factor_table(size_t table_off, int ix, double nominal_area);
/** A port of the proportional 5/3 distributor at spool state iu: opens for u > 0 (neg = 0) or
 * u < 0 (neg = 1) past the dead band (src/circuit/propvalve.c). */
pneu_factor pneu_factor_prop(int iu, int neg, double deadband);
/** The named signal of index sig (signals.h), clamped to 0 .. 1; invert: 1 - that. */
pneu_factor pneu_factor_signal(int sig, int invert);
/** Opening of a proportional port at signed spool position s (= u or -u) with dead band δ:
 * a = clamp((s - δ)/(1 - δ), 0, 1); *da = da/ds. */
double pneu_prop_opening(double s, double deadband, double *da);
pneu_opening_src pneu_open_shut(void);
pneu_opening_src pneu_open1(pneu_factor a);
pneu_opening_src pneu_open2(pneu_factor a, pneu_factor b);

#endif
