/*
 * The circuit's discrete state: the bodies' modes, the switched edges, the PLC, the
 * proportional Р2 and the on/off valves' timing. It changes only at located events
 * (pneu_circuit_handle, pneu_circuit_settle).
 */
#ifndef PNEU_CIRCUIT_MODES_H
#define PNEU_CIRCUIT_MODES_H

#include "circuit/dirvalve.h"
#include "circuit/layout.h"
#include "circuit/lift.h"
#include "circuit/netlist.h"
#include "circuit/signals.h"
#include "control/plc.h"
#include "pneudrive/params.h"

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
  int body[PNEU_MAX_BODIES];    /* the bodies' modes (pneu_body_mode), pneu_circuit.body's order */
  int contact[PNEU_MAX_BODIES]; /* their end-stop contacts: -1 low, +1 high, 0 free */
  int alpha[PNEU_MAX_BRAKES];  /* each brake engaged, eq. (1) (pneu_circuit.brake's order) */
  int piston[PNEU_MAX_BRAKES]; /* each brake's piston body mode (spring-applied) */
  int spool[PNEU_MAX_SPOOLS]; /* spool body modes (circuit level) */
  int edge[PNEU_NET_MAX_EDGES]; /* switched edges (check valves): 1 open, 0 closed */
  int stopped;      /* carriage at rest braked */
  pneu_plc plc;
  pneu_prop_mode prop; /* proportional Р2 (strategies afe, profile, rate) */
  pneu_valve_mode valve; /* the on/off valves' delay and lag (valvetiming.c) */
  pneu_dirvalve_mode dv[PNEU_MAX_DIRVALVES]; /* the directional valves (dirvalve_switch.c) */
  pneu_lift_mode lift; /* the pressure-switched paths (lift.c) */
  pneu_signal_modes sig; /* the named signals' values and their sources' states (signals.h) */
} pneu_modes;

#endif
