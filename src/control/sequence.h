/*
 * A step program's logic (GRAFCET / IEC 60848 in spirit, one active step): which step follows,
 * which values its outputs take, whether the program is well formed. Pure functions of the
 * program (pneu_sequence_def, pneudrive/params.h) and of the values its conditions read; the
 * circuit's part (src/circuit/seqpart.c) evaluates the conditions on the state, makes them
 * event indicators and applies a located transition.
 *
 * Semantics: the first step is active at the start. A transition of the active step whose
 * condition holds fires (the first listed if several hold): its step is left, its target step
 * entered, and the conditions of the new step are looked at at once (a chain of transitions
 * that hold fires in one instant, at most PNEU_SEQ_STEPS of them). An output takes, while a
 * step is active, the value of the step's action on it ("actions"); without one, its stored
 * value: the value a step's "set" gave it on entry to that step, else its initial value.
 */
#ifndef PNEU_CONTROL_SEQUENCE_H
#define PNEU_CONTROL_SEQUENCE_H

#include <stddef.h>

#include "pneudrive/params.h"

/** The indicator of transition tr: >= 0 while its condition holds. ref: the value its
 * reference reads now (IF); t - t_enter: the time the step has been active (AFTER). */
double pneu_seq_indicator(const pneu_seq_transition *tr, double ref, double t, double t_enter);

/** Step `step` is entered: its stored actions ("set") into stored[0 .. noutputs). */
void pneu_seq_enter(const pneu_sequence_def *q, int step, double *stored);

/** The outputs' values while step `step` is active, from the stored ones, into out. */
void pneu_seq_outputs(const pneu_sequence_def *q, int step, const double *stored, double *out);

/** The index of step name in q, -1 if none. */
int pneu_seq_step_find(const pneu_sequence_def *q, const char *name);

/** The program's own rules (names aside): every step reachable from the first, every step but
 * a final one left by a transition, at least one step. 1 if fine; else 0, why (size n), and
 * *step or *trans the entry to blame (-1 none). */
int pneu_seq_check(const pneu_sequence_def *q, char *why, size_t n, int *step, int *trans);

#endif
