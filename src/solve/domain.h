/*
 * The physical domain of the state vector (issue 11): bounds that every state of a valid run
 * keeps, derived from the names, units and layout the circuit publishes (state_unit, L.x) and
 * the parameters, so they follow any layout:
 *
 *   every state in Pa       0 < p < 100·p_м   absolute pressure; the upper bound is 100 times
 *                                              the supply (see docs/model.md, "Physical domain")
 *   every state in K        T > 0             absolute temperature (gas.thermal = energy)
 *   the carriage x          -x01 <= x <= L + x02
 *                                              the end stops plus a penetration of at most the
 *                                              dead length on that side (there the piston meets
 *                                              the end cap and the chamber volume is zero)
 *
 * The solver layer adds one event indicator per bound after the circuit's own (they never
 * cross in a valid run, so they do not change its steps) and checks the state explicitly
 * where it is set rather than integrated (the start, after each event's projection).
 */
#ifndef PNEU_SOLVE_DOMAIN_H
#define PNEU_SOLVE_DOMAIN_H

#include <stddef.h>

#include "circuit/circuit.h"

#define PNEU_DOMAIN_MAX (2 * PNEU_MAX_STATES)
#define PNEU_DOMAIN_P_FACTOR 100.0 /* pressures below 100 p_м */

typedef struct pneu_domain_bound {
  int state;    /* index in y */
  int upper;    /* 1: y < limit (y <= limit for the carriage), 0: y > limit (y >= limit) */
  int closed;   /* the limit itself is inside the domain */
  double limit; /* in the state's unit */
  const char *why;
} pneu_domain_bound;

typedef struct pneu_domain {
  int n;
  pneu_domain_bound b[PNEU_DOMAIN_MAX];
} pneu_domain;

/** The bounds of circuit c's state vector (c initialised); returns their number. */
int pneu_domain_init(pneu_domain *d, const pneu_circuit *c);

/** Indicators g[0..n-1], positive inside the domain, zero on a bound. */
void pneu_domain_indicators(const pneu_domain *d, const double *y, double *g);

/** Index of the first bound y breaks, or -1 if y is inside the domain. */
int pneu_domain_broken(const pneu_domain *d, const double *y);

/** "p1 > 0 Pa (absolute pressure)": bound k as text. */
void pneu_domain_describe(const pneu_domain *d, const pneu_circuit *c, int k, char *buf,
                          size_t size);

#endif
