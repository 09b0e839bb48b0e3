/*
 * Private: a trace column as a function of time, piecewise linear between rows (the five-stage
 * report, the fit's resampling of the model at measured instants, and the bench's comparison of
 * two traces on a common grid can all use these). Rows must be in non-decreasing time; an event
 * adds a row at the event time, so a time may repeat: the later of such rows is used.
 */
#ifndef PNEU_IO_TRACEVAL_H
#define PNEU_IO_TRACEVAL_H

#include <stddef.h>

#include "pneudrive/sim.h"

/** Index of the last row with time <= t (0 if t precedes every row, or there are no rows). */
size_t pneu_trace_row_at(const pneu_trace *tr, double t);

/** Column col at time t: linear between rows, constant beyond the ends; NaN without rows. */
double pneu_trace_value_at(const pneu_trace *tr, int col, double t);

/**
 * Statistics of column col over [t0, t1], the ends interpolated (pneu_trace_value_at): *mean
 * the exact trapezoidal mean of the piecewise linear column (the value at t0 if t1 <= t0),
 * *min and *max over the two end values and the rows inside. min and max may be NULL. The trace
 * must have rows.
 */
void pneu_trace_window(const pneu_trace *tr, int col, double t0, double t1, double *mean,
                       double *min, double *max);

#endif
