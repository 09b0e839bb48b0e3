/*
 * The proportional Р2 and its command strategies (propvalve.c): its states, indicators and
 * events inside the circuit.
 */
#ifndef PNEU_CIRCUIT_PROPVALVE_H
#define PNEU_CIRCUIT_PROPVALVE_H

#include "circuit/drive.h"
#include "pneudrive/params.h"
#include "pneudrive/trace.h"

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

#endif
