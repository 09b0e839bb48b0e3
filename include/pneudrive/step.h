/**
 * @file step.h
 * The drive as a plant stepped from outside: the article's PLC (Fig. 5) is replaced by commands
 * the caller sets between steps, the way a real PLC (over Modbus, `pneudrive plant`), an FMI
 * co-simulation master or a test drives it.
 *
 * Usage:
 *   pneu_stepper *sp; pneu_stepper_create(&sp, &params, &err);
 *   int supply = pneu_stepper_find_command(sp, "R2.supply");
 *   pneu_stepper_set_command(sp, supply, 1.0, &err);
 *   for (int k = 1; k <= 1000; ++k) {
 *     pneu_stepper_advance(sp, k * 1e-3, &err);       // to t = k ms
 *     pneu_step_outputs o; pneu_stepper_outputs(sp, &o); // o.x, o.dd_slow, o.brake_engaged ...
 *   }
 *   pneu_stepper_destroy(sp);
 *
 * Commands. The actuators are discovered from the configured drive's netlist: every valve
 * command of the PLC that an opening of a restriction follows (program level) or that
 * energises a spool (circuit level). Each is named "<component>.<command>" after the netlist
 * component the command drives (the distributor Р1, Р2, Р3, or the PLC itself where the netlist
 * routes the command directly), e.g. "R2.supply", "R2.drain", "R2.drain_fast", "R1.sensor",
 * "R3.brake" for examples/paper.json. A command is a switch (0 off, 1 on), or, for the
 * proportional Р2 (control.strategy afe or profile, examples/afe.json), the spool position
 * "R2.spool" in [-1, 1] (+1: supply to chamber 1 and chamber 2 to exhaust fully open, -1 the
 * reverse), which the spool's stepper motor reaches at its rate limit, rounded to whole steps
 * (src/circuit/propvalve.c); the strategy itself is off. All commands start off (the spool
 * centred): the plant at t = 0 is the drive at rest before the PLC's command A.
 *
 * Time. pneu_stepper_advance integrates (CVODE or ARKODE, as sim.solver says) to the given
 * time; every switch of the drive inside the step (stick/slip, end stops, the brake, check
 * valves) is located by the solver's root finder, exactly as in pneu_sim_run. A command changed
 * between two steps is an event at the step boundary: the modes are settled and the integrator
 * restarted at that time, so the new command acts from the boundary on, exactly. The PLC's own
 * thresholds (x_slow, dp_brake, ...) are not used: the caller is the PLC.
 *
 * Failures. A solver failure (or a state leaving its physical domain) returns PNEU_ESOLVER with
 * the located message of pneu_sim_run; the stepper keeps the state reached and refuses to
 * advance until pneu_stepper_reset. The library never prints.
 */
#ifndef PNEUDRIVE_STEP_H
#define PNEUDRIVE_STEP_H

#include "pneudrive/export.h"
#include "pneudrive/params.h"
#include "pneudrive/sim.h"
#include "pneudrive/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Most commands a stepper has. */
#define PNEU_STEP_MAX_COMMANDS 16
/** Most chamber pressures a stepper reports (the netlist's chambers). */
#define PNEU_STEP_MAX_PRESSURES 16

/** What kind of value a command takes. */
typedef enum pneu_step_command_kind {
  PNEU_STEP_SWITCH = 0,      /**< 0 off, 1 on (a value is on if > 0.5) */
  PNEU_STEP_PROPORTIONAL = 1 /**< a spool position in [-1, 1] (the proportional Р2) */
} pneu_step_command_kind;

/** Description of one command. */
typedef struct pneu_step_command_info {
  const char *name;  /**< "<component>.<command>", e.g. "R2.supply"; unique */
  const char *label; /**< what it does, naming its part, e.g. "R2 energised: supply to ..." */
  pneu_step_command_kind kind;
} pneu_step_command_info;

/** Status of a stepper (the plant's fault code). */
typedef enum pneu_step_state {
  PNEU_STEP_RUNNING = 0, /**< stepping normally */
  PNEU_STEP_FAILED = 1   /**< the solver failed: pneu_stepper_reset to go on */
} pneu_step_state;

/** What the plant shows its controller, at the stepper's time. SI, absolute pressures. */
typedef struct pneu_step_outputs {
  double t;         /**< [s] simulated time */
  double x;         /**< [m] carriage position */
  double v;         /**< [m/s] carriage speed */
  double dd_slow;   /**< [Pa] pressure sensor ДД: P3 - P4 (the jet sensor's nozzle lines) */
  double dd_brake;  /**< [Pa] pressure sensor ДД: P4 - p_a */
  int brake_engaged; /**< 1 if the brake acts on the carriage (α = 1, eq. 1) */
  int at_rest;       /**< 1 if the carriage sticks (static friction or brake holds it) */
  int at_end_stop;   /**< -1 on the low end stop, +1 on the high one, 0 free */
  double spool;      /**< [-] proportional Р2: spool position u in [-1, 1]; 0 without one */
  int state;         /**< pneu_step_state */
  long events;       /**< events located so far (switches of the drive and command changes) */
} pneu_step_outputs;

typedef struct pneu_stepper pneu_stepper; /**< opaque stepper (owns a pneu_sim) */

/** Create a stepper for parameters p (validated first) at t = 0, every command off. */
PNEU_API pneu_status pneu_stepper_create(pneu_stepper **out, const pneu_params *p,
                                         pneu_error *err);

/** Destroy (NULL is fine). */
PNEU_API void pneu_stepper_destroy(pneu_stepper *sp);

/** Back to t = 0, the initial state, every command off; clears a failure. */
PNEU_API pneu_status pneu_stepper_reset(pneu_stepper *sp, pneu_error *err);

/** Number of commands. */
PNEU_API int pneu_stepper_command_count(const pneu_stepper *sp);

/** Description of command i; PNEU_EINVAL if out of range. */
PNEU_API pneu_status pneu_stepper_command_info(const pneu_stepper *sp, int i,
                                               pneu_step_command_info *out);

/** Index of the command called name, -1 if none. */
PNEU_API int pneu_stepper_find_command(const pneu_stepper *sp, const char *name);

/**
 * Set command i to value (a switch: on if value > 0.5; a spool position: in [-1, 1], else
 * PNEU_ERANGE). Takes effect at the stepper's current time, at the start of the next
 * pneu_stepper_advance. PNEU_EINVAL if i is out of range or the value is not finite.
 */
PNEU_API pneu_status pneu_stepper_set_command(pneu_stepper *sp, int i, double value,
                                              pneu_error *err);

/** Value of command i as set (0 or 1, a spool position; NaN if out of range). */
PNEU_API double pneu_stepper_command(const pneu_stepper *sp, int i);

/**
 * Advance to time t (>= the current time; t equal to it applies pending commands only).
 * PNEU_EINVAL for a time before the current one or not finite; PNEU_ESOLVER on a solver
 * failure (located message) or if the stepper failed before.
 */
PNEU_API pneu_status pneu_stepper_advance(pneu_stepper *sp, double t, pneu_error *err);

/** The current time [s]. */
PNEU_API double pneu_stepper_time(const pneu_stepper *sp);

/** The outputs at the current time. */
PNEU_API void pneu_stepper_outputs(const pneu_stepper *sp, pneu_step_outputs *out);

/** The body whose position, speed, rest and end stop the outputs give: the one the
 * controller's port a names; NULL when it is the netlist's first body (the carriage). */
PNEU_API const char *pneu_stepper_body(const pneu_stepper *sp);

/** Number of chamber pressures (the netlist's chambers, in netlist order). */
PNEU_API int pneu_stepper_pressure_count(const pneu_stepper *sp);

/** Netlist name of chamber i ("P1", ...); NULL if out of range. */
PNEU_API const char *pneu_stepper_pressure_name(const pneu_stepper *sp, int i);

/** [Pa] absolute pressure of chamber i at the current time; NaN if out of range. */
PNEU_API double pneu_stepper_pressure(const pneu_stepper *sp, int i);

/** Number of component flows shown: those of the components whose type gives its flow a trace
 * column of its own (docs/extending.md), in netlist order. */
PNEU_API int pneu_stepper_flow_count(const pneu_stepper *sp);

/** Netlist name of the component of flow i ("rv1"); NULL if out of range. */
PNEU_API const char *pneu_stepper_flow_name(const pneu_stepper *sp, int i);

/** [kg/s] mass flow i (from the component's port a to b) at the current time; NaN if out of
 * range. */
PNEU_API double pneu_stepper_flow(const pneu_stepper *sp, int i);

/** One trace row (PNEU_COL_COUNT values, trace.h) at the current time; the stage column is the
 * phase the valve commands stand for, as the model API (model.h) reports it for the same
 * commands: 4 D with the brake commanded, else 3 C with the supply shut (every command off, as
 * at the start), else 2 B at the program level with the fast drain shut, else 1 A; with the
 * proportional Р2 (which the model API has no input for), unless the brake is commanded, as an
 * afe run shows it: 1 A with the spool commanded towards +1, 2 (F) towards -1, 3 centred; 5
 * once the carriage came to rest braked. */
PNEU_API void pneu_stepper_trace_row(const pneu_stepper *sp, double *row);

/** The solver statistics since creation or the last reset. */
PNEU_API void pneu_stepper_stats(pneu_stepper *sp, pneu_stats *out);

#ifdef __cplusplus
}
#endif
#endif
