/*
 * The PLC: discrete switching logic of the cycle (Fig. 1, Fig. 2, listing Fig. 5).
 *
 * It sees only sensor outputs (pneu_plc_inputs) and writes valve commands (pneu_plc). Its
 * thresholds are event indicators located by the solver (pneu_plc_roots); pneu_plc_fire applies
 * a located crossing. Commands:
 *   A  start: supply chamber 1, drain chamber 2 through the open throttle, feed the jet sensor
 *   B  slow down: drain throttled
 *   C  supply and drain closed
 *   D  brake
 * program level: A at t = 0; B at x >= x_slow; D at x >= x_brake; C at x >= x_close (the
 *   listing's position switches; the listing's f5 also opens at B). feedback: B and D from the
 *   measured position and speed, C with D (the final valves) unless x_close comes first.
 * circuit level: A at t = 0 (Р1, Р2 energised); B when ДД reads P3 - P4 >= dp_slow (spool 4 has
 *   already throttled the drain pneumo-mechanically; the PLC records it); C and D together when
 *   ДД reads P4 - p_a >= dp_brake: Р2 de-energised, pilot of Р3 pressurised.
 */
#ifndef PNEU_CONTROL_PLC_H
#define PNEU_CONTROL_PLC_H

#include <stddef.h>

#include "pneudrive/params.h"

/** What the PLC can see. */
typedef struct pneu_plc_inputs {
  double x;        /* [m] position (program level: the listing's coordinate switches) */
  double dd_slow;  /* [Pa] ДД: P3 - P4 */
  double dd_brake; /* [Pa] ДД: P4 - p_a */
  double v;        /* [m/s] speed (feedback: the jet sensor's reading, with noise) */
  double t;        /* [s] time (feedback: the noise and the delay's timer) */
} pneu_plc_inputs;

/** Commands and latches. All 0/1. */
typedef struct pneu_plc {
  int level;      /* pneu_level */
  int strategy;   /* pneu_strategy: the thresholds below act only for abcde */
  int phase;      /* last command issued, pneu_phase */
  int cmd_b, cmd_c, cmd_d; /* latched commands */
  /* valve commands */
  int supply;     /* program: supply port open; circuit: Р2 energised */
  int drain_fast; /* program: open drain path */
  int drain;      /* program: drain (both paths) allowed */
  int feed2;      /* program: jet sensor feed 2 (listing f5) */
  int sensor;     /* circuit: Р1 energised */
  int brake;      /* D issued: Р3 switched (program) / pilot pressurised (circuit) */
  /* feedback: a command whose condition was met waits control.fb.delay */
  int sensed_b, sensed_d; /* the condition of B, D was met ... */
  double due_b, due_d;    /* [s] ... and the command issues at this time */
  double t_now;           /* [s] time of the crossing being fired (set before pneu_plc_fire) */
  double delay;           /* [s] control.fb.delay (set at the start by the caller) */
  int external;           /* 1: its valve commands follow named signals (a step program's
                             outputs bound to its inputs, signals.h): no thresholds of its own,
                             cmd_c = supply and drain shut (pneu_plc_follow) */
} pneu_plc;

/** PLC valve commands, in the order of pneu_plc's fields. */
typedef enum pneu_plc_output {
  PNEU_PLC_OUT_SUPPLY = 0,
  PNEU_PLC_OUT_DRAIN_FAST,
  PNEU_PLC_OUT_DRAIN,
  PNEU_PLC_OUT_FEED2,
  PNEU_PLC_OUT_SENSOR,
  PNEU_PLC_OUT_BRAKE,
  PNEU_PLC_OUT_COUNT
} pneu_plc_output;

/** Offset of a PLC valve command's int field inside pneu_plc. */
size_t pneu_plc_output_offset(pneu_plc_output out);
/** The int field (0 or 1) of a PLC valve command inside plc. */
int *pneu_plc_output_field(pneu_plc *plc, pneu_plc_output out);
/** The PLC made a passive holder of commands given from outside (the stepper of a plant, an
 * FMU's inputs): B, C and D latched as issued, so its indicators are constant (pneu_plc_roots
 * gives +1 for a latched command) and never fire; the valve commands are left to the caller. */
void pneu_plc_hold_external(pneu_plc *plc);
/** The valve commands given by named signals (external = 1): cmds[k] for output k (-1: kept),
 * the phase they stand for (pneu_plc_external_phase), C issued while supply and drains are
 * shut. *changed = 1 if a command changed. Returns the commands this issues as pneu_plc_fire
 * does (1 << PNEU_PHASE_*: B when the program level's fast drain shuts, D when the brake is
 * commanded, C when supply and drains are all shut), each once per cycle. */
unsigned pneu_plc_follow(pneu_plc *plc, const int cmds[PNEU_PLC_OUT_COUNT], int *changed);

/** The phase (pneu_phase) that the valve commands in plc's fields stand for when they are given
 * from outside (pneu_plc_hold_external): D with the brake commanded; else C with the supply
 * shut; else, at the program level, B with the fast drain shut (the throttled drain); else A.
 * The stepper (solve/step.c) and the model API (circuit/model.c) both report it. */
int pneu_plc_external_phase(const pneu_plc *plc);

/** Bits of pneu_plc_fire's mask besides 1 << PNEU_PHASE_*: feedback's B, D condition met, the
 * command pending for the delay (its own event). As phase numbers: 1 << PNEU_PLC_SENSED_*. */
enum { PNEU_PLC_SENSED_SLOW = 8, PNEU_PLC_SENSED_BRAKE = 9 };

/**
 * Feedback's measured position and speed at time t: x + noise_x ν_x(t), v + noise_v ν_v(t),
 * with ν a unit-RMS band-limited noise, the sum of 8 sines of frequencies in
 * [noise_bw/10, noise_bw] and phases drawn from control.fb.seed (splitmix64): smooth in t, so
 * the indicators built on it are root functions the solver can locate; the same seed gives
 * the same noise.
 */
void pneu_plc_measure(const pneu_feedback_params *fb, double t, double x, double v, double *xm,
                      double *vm);

/** The PLC's event indicators, one per pending command (their order in pneu_plc_roots' g). */
typedef enum pneu_plc_indicator {
  PNEU_PLC_IND_SLOW = 0,  /* B: x >= x_slow (program) / ДД P3 - P4 >= dp_slow (circuit) */
  PNEU_PLC_IND_BRAKE = 1, /* D: x >= x_brake (program) / ДД P4 - p_a >= dp_brake (circuit) */
  PNEU_PLC_IND_CLOSE = 2, /* C: x >= x_close (program); circuit: none, C comes with D */
  PNEU_PLC_NROOTS = 3
} pneu_plc_indicator;

/** 1 if every valve is in its final state of the cycle: the brake commanded, and the supply
 * and drain shut (C issued; at the circuit level C comes with D; with the proportional Р2 the
 * spool is commanded to its centre with D). A trapezoid at rest before its close point x_close
 * keeps the supply open, and the pressure behind the carriage rises until the brake and static
 * friction give way: its valves are not final, and it is not positioned however long it holds. */
int pneu_plc_final(const pneu_plc *plc);

/** Reset to the start of a cycle and issue A. */
void pneu_plc_start(pneu_plc *plc, int level);

/** Event indicators: one per pending command (a latched command's indicator is +1). */
void pneu_plc_roots(const pneu_plc *plc, const pneu_control_params *cp, const pneu_plc_inputs *in,
                    double g[PNEU_PLC_NROOTS]);

/** 1 if indicator `which` still stands for a pending command at this level. */
int pneu_plc_armed(const pneu_plc *plc, pneu_plc_indicator which);

/**
 * Indicator `which` crossed zero in `direction` (+1 rising, -1 falling): issue its command.
 * Returns a bit mask of commands issued (1 << PNEU_PHASE_*), 0 if none (a falling crossing).
 */
unsigned pneu_plc_fire(pneu_plc *plc, pneu_plc_indicator which, int direction);

#endif
