/*
 * Named signals on the circuit (issue 24): a signal is a named value -- a solenoid's 0/1, a
 * proportional command value, a sensor's switched output -- that is constant between events
 * and changed only at located events by its source (a step controller, a sensor, a timed
 * step; later an FMU input or the plant's coil).
 *
 * THE INTERFACE
 *
 * Names. A signal is "SOURCE.OUTPUT": a netlist component SOURCE of a type with signal ops
 * (pneu_comp_type.signal, kind PNEU_COMP_SIGNAL) and one of the outputs its ops list for that
 * instance ("SEQ.Y1", "LS2.out"). The table is made at build time from the netlist alone, in
 * the netlist's order of the sources and each source's order of its outputs
 * (pneu_signals_collect): the same netlist always gives the same indices.
 *
 * Values. The circuit's table is pneu_circuit.sig (names, sources); the values live in the
 * modes, pneu_circuit.m.sig.value[i] (pneu_signal_value), set at the start from each output's
 * initial value and changed only by the source's fire() at a located event (its indicators are
 * the circuit's, root-found by the solver; no `if` in the derivatives).
 *
 * Following a signal:
 *   - a restriction directly: "open": "SEQ.Y1" -- its opening is the value clamped to 0..1
 *     (a 2/2 valve as one restriction);
 *   - a part's port (parts.h): a port factor {PNEU_PF_SIGNAL, k, invert, PNEU_VIA_SELF} follows
 *     the part's input k (the k-th name of its type's signal ops' inputs, e.g. {"sol14",
 *     "sol12", NULL}); the netlist binds the input by name in the component's "in" member:
 *         {"name": "V1", "type": "valve_5_2", "in": {"sol14": "SEQ.Y1"}}
 *     (stored in pneu_component_def.in[k]; "in": "SEQ.Y1" binds input 0). Every input of a
 *     part must be bound to a signal of the netlist (a located error otherwise);
 *   - a part's own code (its rhs, its timing, V's valves): pneu_signal_input(c, comp, k) gives
 *     the index of the signal input k of netlist component comp is bound to (-1 if none), and
 *     pneu_signal_value(c, index) its value at this instant.
 *
 * A source (the ops below) lists its outputs and their initial values, checks its component,
 * has nroots indicators of its own (appended after the circuit's others, so a drive without
 * sources keeps every index), and fire() changes its outputs when one of them is located (or,
 * found == NULL, settles: fires whatever already holds at an event or the start).
 */
#ifndef PNEU_CIRCUIT_SIGNALS_H
#define PNEU_CIRCUIT_SIGNALS_H

#include <stddef.h>

#include "pneudrive/params.h"
#include "pneudrive/trace.h"

struct pneu_circuit;
struct pneu_comp_type;

/** Most signals of a circuit, and most signal sources. */
#define PNEU_MAX_SIGNALS 32
#define PNEU_MAX_SIGNAL_SOURCES 16
/** Most indicators of one source. */
#define PNEU_SIGNAL_MAX_ROOTS 32
/** Size of an output's name within its source ("Y1", "out"), with the NUL. */
#define PNEU_SIGNAL_OUT 16

/** One output of a source: its name within the source and its value at the start. */
typedef struct pneu_signal_out {
  char name[PNEU_SIGNAL_OUT];
  double init;
} pneu_signal_out;

/** A source of the circuit: its netlist component, its outputs and its indicators. */
typedef struct pneu_signal_src {
  int comp;         /* index in the netlist */
  const struct pneu_signal_ops *ops;
  int first, n;     /* its outputs: signals first .. first + n - 1 */
  int root, nroots; /* its indicators in the circuit's g (root: the first) */
  int slot;         /* its index in pneu_signal_modes' per-source state */
  int arg[PNEU_SIGNAL_MAX_ROOTS];  /* what each indicator reads, resolved by its build op ... */
  int argk[PNEU_SIGNAL_MAX_ROOTS]; /* ... and of which kind (the source's own meaning) */
} pneu_signal_src;

/** The circuit's signals (pneu_circuit.sig). */
typedef struct pneu_signals {
  int n;
  char name[PNEU_MAX_SIGNALS][PNEU_SIGNAL_NAME]; /* "SOURCE.OUTPUT" */
  double init[PNEU_MAX_SIGNALS];
  int source[PNEU_MAX_SIGNALS]; /* its source, an index of src */
  int nsrc;
  pneu_signal_src src[PNEU_MAX_SIGNAL_SOURCES];
  int nroots;                   /* all the sources' indicators */
  /* the bindings of the parts' inputs: part component i's input k is signal input[i][k] (-1) */
  int input[PNEU_NETLIST_MAX][PNEU_COMP_INPUTS];
  int plc; /* the netlist's controller (part role PNEU_PART_CONTROLLER) if its inputs are bound:
              its valve commands follow them (pneu_signals_follow_plc), else -1 */
} pneu_signals;

/** The discrete state of the signals (pneu_modes.sig): values and each source's own state. */
typedef struct pneu_signal_modes {
  double value[PNEU_MAX_SIGNALS];
  double stored[PNEU_MAX_SIGNALS];        /* a step controller's stored ("set") values */
  int state[PNEU_MAX_SIGNAL_SOURCES];     /* a step controller's active step, ... */
  double t_enter[PNEU_MAX_SIGNAL_SOURCES]; /* [s] ... since when (its step timers) */
} pneu_signal_modes;

/** What a type that sources or reads signals does (pneu_comp_type.signal). */
typedef struct pneu_signal_ops {
  /* the signals an instance reads, bound by its "in" member: names, NULL-ended (NULL: none) */
  const char *const *inputs;
  /* a source: the outputs of component i of d (names, initial values) into out (at most max);
   * their number. NULL: the type sources none. */
  int (*outputs)(const pneu_params *p, const pneu_netlist_def *d, int i, pneu_signal_out *out,
                 int max);
  /* its own checks of component i of d (the table of d's signals given): 1 if fine; else 0,
   * why (size n) "netlist.NAME...: ..." and *port (0 a, 1 b, 2 open/params, -1 the component,
   * 3 its "in"). NULL: none. */
  int (*check)(const pneu_params *p, const pneu_netlist_def *d, int i, const pneu_signals *s,
               char *why, size_t n, int *port);
  /* its number of indicators, at most PNEU_SIGNAL_MAX_ROOTS (NULL: none) */
  int (*nroots)(const pneu_params *p, const pneu_netlist_def *d, int i);
  /* its indicators at (t, y) into g (nroots values) */
  void (*roots)(const struct pneu_circuit *c, const pneu_signal_src *s, double t, const double *y,
                double *g);
  /* found: its located crossings (+1, -1, 0 each; NULL: settle, whatever already holds); g its
   * indicators at (t, y). Changes its outputs (c->m.sig), writes events from ev[n]; returns
   * their count; *changed = 1 if an output changed. */
  int (*fire)(struct pneu_circuit *c, const pneu_signal_src *s, double t, double *y,
              const int *found, const double *g, pneu_event *ev, int n, int *changed);
  /* the name of its indicator k into buf (FMU, diagnostics) */
  void (*root_name)(const struct pneu_circuit *c, const pneu_signal_src *s, int k, char *buf,
                    size_t n);
  /* at the start, after the values are set from the outputs' initial ones (NULL: nothing) */
  void (*start)(struct pneu_circuit *c, const pneu_signal_src *s, double t);
  /* at build: resolve what its indicators read into s->arg, s->argk (NULL: nothing) */
  void (*build)(const struct pneu_circuit *c, pneu_signal_src *s);
  /* where its check's error of port (>= PNEU_SIGNAL_PORT_AT) is, in the file: 1 and *line,
   * *col if known (NULL: none) */
  int (*locate)(const pneu_params *p, int port, int *line, int *col);
  /* 1: its component carries a step program ("steps", "transitions": src/io/config_sequence.c
   * reads it into pneu_params.sequence) */
  int program;
  /* 1: its inputs may be left unbound (the PLC: bound, its commands follow the signals) */
  int inputs_optional;
} pneu_signal_ops;

/** A check's port from this on is the source's own place (pneu_signal_ops.locate). */
#define PNEU_SIGNAL_PORT_AT 16

/** The signals of netlist d at p (names, sources, indicator counts; not the bindings) into s.
 * Returns s->n, or -1 if they exceed the limits (the check says which). */
int pneu_signals_collect(const pneu_params *p, const pneu_netlist_def *d, pneu_signals *s);

/** The sources the engine has (types.c's rows): a signal stepped at a time (sigstep.c), the
 * step controller (seqpart.c), the pressure and limit switches (sensors.c). */
extern const pneu_signal_ops pneu_sigstep_ops, pneu_sequence_ops, pneu_pressure_switch_ops,
    pneu_limit_switch_ops;
extern const pneu_param_info pneu_sigstep_frag[], pneu_pressure_switch_frag[],
    pneu_limit_switch_frag[];
extern const size_t pneu_sigstep_nfrag, pneu_pressure_switch_nfrag, pneu_limit_switch_nfrag;
/** The PLC's inputs (controller.c): its valve commands, bound or not. */
extern const pneu_signal_ops pneu_controller_signal_ops;

/** A source's nroots op for a source with one indicator (sigstep.c, sensors.c). */
int pneu_signal_one_root(const pneu_params *p, const pneu_netlist_def *d, int i);

/** The index of the signal called name in s, -1 if none. */
int pneu_signal_find(const pneu_signals *s, const char *name);

/** The signals' names, ", "-separated, into buf (size n; "none" if there are none). */
const char *pneu_signal_names(const pneu_signals *s, char *buf, size_t n);

/** The index of the input called name of type t's signal ops, -1 if none. */
int pneu_signal_input_index(const struct pneu_comp_type *t, const char *name);

/** Check d's signals: every source's own check, every part's inputs bound to known signals.
 * 1 if fine; else 0, why, *bad (the component) and *port (as pneu_signal_ops.check). */
int pneu_signals_check(const pneu_params *p, const pneu_netlist_def *d, char *why, size_t n,
                       int *bad, int *port);

/** Build c->sig from c's netlist, its indicators from first (returns first + their number). */
int pneu_signals_build(struct pneu_circuit *c, int first);

/** The values at the start (c->m.sig; the modes are zeroed before). */
void pneu_signals_start(struct pneu_circuit *c, double t);

/** The sources' indicators into g (the circuit's, at c->sig.src[k].root). */
void pneu_signals_roots(const struct pneu_circuit *c, double t, const double *y, double *g);

/** Apply the sources' located crossings (found: the circuit's rootsfound; NULL: settle). */
int pneu_signals_fire(struct pneu_circuit *c, double t, double *y, const int *found,
                      const double *g, pneu_event *ev, int n, int *changed);

/** The PLC's valve commands from the signals bound to its inputs (c->sig.plc >= 0: input k is
 * pneu_plc_output k, a command on while its signal is >= 0.5); *changed = 1 if one changed;
 * the commands issued (pneu_plc_follow). */
unsigned pneu_signals_follow_plc(struct pneu_circuit *c, int *changed);

/** The index of the signal input k of netlist component comp is bound to, -1 if none. */
int pneu_signal_input(const struct pneu_circuit *c, int comp, int k);

/** The value of signal i at this instant (0 if i < 0). */
double pneu_signal_value(const struct pneu_circuit *c, int i);

/** Where the check's error at port of component comp of p's netlist is (a source's own place,
 * port >= PNEU_SIGNAL_PORT_AT): 1 and *line, *col if known. */
int pneu_signal_locate(const pneu_params *p, int comp, int port, int *line, int *col);

/** The name of indicator r of the circuit if a source's, into buf; 1 if it is one. */
int pneu_signals_root_name(const struct pneu_circuit *c, int r, char *buf, size_t n);

#endif
