/**
 * @file model.h
 * The drive as a hybrid ODE at the model-exchange level: what an FMU (src/fmu/), a real-time
 * loop or an external integrator needs, without pneudrive's solver. Built from the same
 * circuit code that pneu_sim_run integrates (src/circuit/): the continuous states y with their
 * derivatives, the event indicators g (every switch pneudrive locates: stick/slip of the
 * carriage, end stops, the PLC's thresholds, the brake, the spools, the check valves), the
 * discrete modes, which change only in pneu_model_event_update, the inputs (external force and,
 * optionally, the valve commands in place of the PLC) and the outputs (the trace columns).
 *
 * An integrator's loop:
 *   pneu_model *m; pneu_model_create(&m, &params, &err);
 *   double y[n], g0[ng], g[ng];  pneu_model_initial(m, y);  pneu_model_indicators(m, 0, y, g0);
 *   loop: advance y with pneu_model_derivatives; pneu_model_indicators(m, t, y, g);
 *         if some g[i] changed sign against g0[i]: pneu_model_event_update(m, t, y, g0, ...)
 *         (modes switched, y possibly reset), then pneu_model_indicators(m, t, y, g0) again.
 * The model holds no solver memory and no global state; instances are independent.
 *
 * The variables (pneu_model_var) name and describe everything an FMU exposes, with value
 * references that are unique and stable for a given parameter set: the CLI writes
 * modelDescription.xml from this table and the FMU serves get/set from it.
 */
#ifndef PNEUDRIVE_MODEL_H
#define PNEUDRIVE_MODEL_H

#include <stddef.h>

#include "pneudrive/export.h"
#include "pneudrive/params.h"
#include "pneudrive/status.h"
#include "pneudrive/trace.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct pneu_model pneu_model; /**< opaque: the circuit, its modes and the inputs */

/** Inputs of the model. The valve commands act only with external commands switched on
 * (pneu_model_set_external); otherwise the PLC writes them. */
typedef enum pneu_model_input {
  PNEU_INPUT_F_EXT = 0,      /**< [N] external force on the carriage F_вн, towards -x (eq. 1) */
  PNEU_INPUT_CMD_SUPPLY,     /**< supply command (program: supply port; circuit: Р2 energised) */
  PNEU_INPUT_CMD_DRAIN_FAST, /**< open drain path (program level) */
  PNEU_INPUT_CMD_DRAIN,      /**< drain allowed (program level) */
  PNEU_INPUT_CMD_FEED2,      /**< jet sensor feed 2, the listing's f5 (program level) */
  PNEU_INPUT_CMD_SENSOR,     /**< jet sensor supply (Р1) */
  PNEU_INPUT_CMD_BRAKE,      /**< brake (Р3 switched / pilot pressurised) */
  PNEU_INPUT_COUNT
} pneu_model_input;

/** Create a model for parameters p (validated first); its state is not initialised yet. */
PNEU_API pneu_status pneu_model_create(pneu_model **out, const pneu_params *p, pneu_error *err);

/** Destroy (NULL is fine). */
PNEU_API void pneu_model_destroy(pneu_model *m);

/** The parameters the model was built from (the last accepted ones). */
PNEU_API const pneu_params *pneu_model_params(const pneu_model *m);

/**
 * Replace the parameters, keeping the discrete modes (a tunable parameter changed at an event).
 * The layout (states and indicators) must stay the same: a parameter that changes it (a model
 * level, a brake type, a thermal model, a netlist) gives PNEU_ECONSIST and nothing changes. The
 * parameters are validated first. Call pneu_model_event_update afterwards: a threshold moved
 * behind the state fires there. The same parameters again (byte for byte) keep the circuit as
 * it was built, without building it again.
 */
PNEU_API pneu_status pneu_model_set_params(pneu_model *m, const pneu_params *p, pneu_error *err);

/** Number of continuous states. */
PNEU_API int pneu_model_state_count(const pneu_model *m);
/** Name ("x", "v", "p1", ...) and SI unit ("m", "m/s", "Pa") of state i; NULL out of range. */
PNEU_API const char *pneu_model_state_name(const pneu_model *m, int i);
PNEU_API const char *pneu_model_state_unit(const pneu_model *m, int i);
/** Typical magnitude of state i (the solver's absolute-tolerance scale); 0 out of range. */
PNEU_API double pneu_model_state_nominal(const pneu_model *m, int i);

/** Number of event indicators. */
PNEU_API int pneu_model_indicator_count(const pneu_model *m);
/** What indicator i stands for, e.g. "carriage stick/slip 0", "PLC B (slow down)"; NULL out of
 * range. */
PNEU_API const char *pneu_model_indicator_name(const pneu_model *m, int i);

/** Initial state y (pneu_model_state_count values) at t = 0; resets and settles the modes (the
 * PLC issues A; with external commands, the commands are the inputs'). */
PNEU_API void pneu_model_initial(pneu_model *m, double *y);

/** Derivatives dy/dt at (t, y) in the current modes. PNEU_ESOLVER if one is not finite. */
PNEU_API pneu_status pneu_model_derivatives(const pneu_model *m, double t, const double *y,
                                            double *ydot);

/** Event indicators g at (t, y) in the current modes (a mode switches where one changes sign). */
PNEU_API void pneu_model_indicators(const pneu_model *m, double t, const double *y, double *g);

/**
 * The event update at (t, y): the indicators whose sign changed from g_before (taken after the
 * previous update, in the current modes) fire in the direction of the change (an indicator now
 * 0 counts as crossed), the switches follow the state, the inputs are applied, the modes are
 * settled; y may be reset (a body that sticks gets v = 0, one hitting a stop its position):
 * *y_changed is then 1. g_before may be NULL (no crossing: an input or parameter changed).
 * Writes up to `max` events (may be NULL) and returns the number of events that happened.
 */
PNEU_API int pneu_model_event_update(pneu_model *m, double t, double *y, const double *g_before,
                                     int *y_changed, pneu_event *events, int max);

/** The trace columns of the model (the standard ones, then the netlist's extra chambers): up to
 * max into out; returns their number, the length of a row of pneu_model_outputs. */
PNEU_API int pneu_model_columns(const pneu_model *m, pneu_column_info *out, int max);

/** One trace row (pneu_model_columns values) at (t, y) in the current modes. */
PNEU_API void pneu_model_outputs(const pneu_model *m, double t, const double *y, double *row);

/** Set an input (commands: 0 or 1). Takes effect in the derivatives at once (the force) or at
 * the next event update (the commands). PNEU_EINVAL for an unknown input or a value that is not
 * finite. */
PNEU_API pneu_status pneu_model_set_input(pneu_model *m, pneu_model_input in, double value);
/** Current value of an input (NaN for an unknown one). */
PNEU_API double pneu_model_get_input(const pneu_model *m, pneu_model_input in);
/** Name of an input ("F_ext", "cmd_supply", ...), unit ("N", "1"), description; NULL if
 * unknown. */
PNEU_API const char *pneu_model_input_name(pneu_model_input in);
PNEU_API const char *pneu_model_input_unit(pneu_model_input in);
PNEU_API const char *pneu_model_input_desc(pneu_model_input in);
/** 1 if command input `in` drives a valve of this model's netlist (else it has no effect). */
PNEU_API int pneu_model_input_used(const pneu_model *m, pneu_model_input in);

/** Valve commands from the inputs (on = 1) instead of the PLC (on = 0, the default); applied
 * at the next pneu_model_initial or event update. */
PNEU_API void pneu_model_set_external(pneu_model *m, int on);
PNEU_API int pneu_model_external(const pneu_model *m);

/** Discrete state for outputs: the controller phase (pneu_phase), the carriage's body mode
 * (0 stuck, 1 sliding +x, 2 sliding -x), the brake engaged (α) and the carriage at rest braked. */
typedef struct pneu_model_modes {
  int phase, carriage, brake_engaged, stopped;
} pneu_model_modes;
PNEU_API pneu_model_modes pneu_model_get_modes(const pneu_model *m);

/* ---- snapshots of the model's own state ---------------------------------------------------- */

/** Everything the model itself holds that determines its future besides (t, y): the accepted
 * parameters, the discrete modes (the carriage's, the contacts, α, the brake piston's, the
 * spools', the check valves', the PLC with its latches, the proportional Р2's mode, the
 * stopped flag), the inputs and the external-commands switch. Opaque, flat (no pointers). */
typedef struct pneu_model_snapshot pneu_model_snapshot;

/** A new snapshot of m (NULL: out of memory or no model); pneu_model_snapshot_free releases it. */
PNEU_API pneu_model_snapshot *pneu_model_snapshot_take(const pneu_model *m);
/** Overwrite snapshot s with m's state now (reuses its memory). */
PNEU_API void pneu_model_snapshot_update(pneu_model_snapshot *s, const pneu_model *m);
/** Put m back into the state of s, which may come from m or from a model of the same layout
 * (same level, brake type, thermal model and netlist): else PNEU_ECONSIST and m unchanged.
 * Any number of times. PNEU_EINVAL for a NULL model or snapshot. The circuit is built again only
 * if the snapshot's parameters differ from m's: a restore to the same parameters (an importer's
 * rollback) puts back the modes and inputs alone (about 26 thousand instructions instead of 0.6
 * million for the reference drive). */
PNEU_API pneu_status pneu_model_snapshot_restore(pneu_model *m, const pneu_model_snapshot *s,
                                                 pneu_error *err);
/** Release (NULL is fine). */
PNEU_API void pneu_model_snapshot_free(pneu_model_snapshot *s);

/* ---- the variables of the model, as an FMU exposes them ------------------------------------ */

/** Type, causality and variability of a variable (FMI's vocabulary, valid in 2.0 and 3.0). */
typedef enum pneu_var_type { PNEU_VAR_FLOAT64 = 0, PNEU_VAR_INT32 = 1, PNEU_VAR_BOOLEAN = 2 } pneu_var_type;
typedef enum pneu_var_causality {
  PNEU_CAUS_PARAMETER = 0, PNEU_CAUS_INPUT, PNEU_CAUS_OUTPUT, PNEU_CAUS_LOCAL, PNEU_CAUS_INDEPENDENT
} pneu_var_causality;
typedef enum pneu_var_variability {
  PNEU_VARY_CONSTANT = 0, PNEU_VARY_FIXED, PNEU_VARY_TUNABLE, PNEU_VARY_DISCRETE, PNEU_VARY_CONTINUOUS
} pneu_var_variability;
/** What a variable reads or writes. */
typedef enum pneu_var_kind {
  PNEU_VARK_TIME = 0,   /**< the independent variable */
  PNEU_VARK_PARAM,      /**< a parameter: of the table or an instance's own, netlist.NAME.KEY
                             (pneu_model_var_param) */
  PNEU_VARK_EXTERNAL,   /**< the switch pneu_model_set_external */
  PNEU_VARK_INPUT,      /**< an input (index: pneu_model_input) */
  PNEU_VARK_OUTPUT,     /**< a trace column (index: the column) */
  PNEU_VARK_STATE,      /**< a continuous state (index) */
  PNEU_VARK_DERIVATIVE, /**< its derivative (index: the state) */
  PNEU_VARK_INDICATOR,  /**< an event indicator (index) */
  PNEU_VARK_BRAKE_ENGAGED, /**< output: the brake engaged, α */
  PNEU_VARK_STOPPED,    /**< output: the carriage at rest braked */
  PNEU_VARK_SENSOR      /**< output: the pressure sensor ДД's signal (index 0: P3 - P4, the
                             slow-down signal; 1: P4 - p_a, the brake signal) */
} pneu_var_kind;

/** One variable. Names of parameters are their keys ("cylinder.bore", "netlist.g3.C"), of states the state
 * names ("x"), of derivatives "der(x)", of outputs the trace columns ("p1_Pa"). */
typedef struct pneu_model_var {
  unsigned vr;            /**< value reference, unique */
  const char *name;
  const char *unit;       /**< SI unit (udunits-style "N.s/m"), "" for none */
  const char *desc;
  pneu_var_type type;
  pneu_var_causality causality;
  pneu_var_variability variability;
  pneu_var_kind kind;
  int index;
  double start;           /**< start value (parameters, inputs, states, constants) */
  int has_start;
  int derivative_of;      /**< DERIVATIVE: the variable index of its state, else -1 */
} pneu_model_var;

/** Number of variables, variable i (NULL out of range), the variable of a value reference. */
PNEU_API int pneu_model_var_count(const pneu_model *m);
PNEU_API const pneu_model_var *pneu_model_var_at(const pneu_model *m, int i);
PNEU_API const pneu_model_var *pneu_model_var_find(const pneu_model *m, unsigned vr);
/** The parameter a variable of kind PNEU_VARK_PARAM reads and writes: the table's entry, or an
 * instance's own (key netlist.NAME.KEY, pneu_param_lookup), its offset in pneu_params; NULL for
 * the other variables. */
PNEU_API const pneu_param_info *pneu_model_var_param(const pneu_model *m, const pneu_model_var *v);
/** Index of variable v in the table (-1 if not one of m's). */
PNEU_API int pneu_model_var_index(const pneu_model *m, const pneu_model_var *v);

/** Value of variable v at (t, y) in the current modes (parameters: the current value). */
PNEU_API double pneu_model_var_value(const pneu_model *m, const pneu_model_var *v, double t,
                                     const double *y);

#ifdef __cplusplus
}
#endif
#endif
