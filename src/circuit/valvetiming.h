/*
 * The on/off valves' switching delay and opening lag (valvetiming.c).
 */
#ifndef PNEU_CIRCUIT_VALVETIMING_H
#define PNEU_CIRCUIT_VALVETIMING_H

#include "circuit/drive.h"
#include "pneudrive/trace.h"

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

#endif
