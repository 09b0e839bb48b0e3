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
 * The solver layer adds the bounds' event indicators after the circuit's own (they never cross
 * in a valid run, so they do not change its steps) and checks the state explicitly where it is
 * set rather than integrated (the start, after each event's projection). The bounds are not
 * one indicator each (that was ~16 root functions at every root evaluation of the program
 * level, each also a root the solver's own unoptimised root check walks, docs/performance.md):
 * ONE indicator stands for all of them, the smallest margin of any bound over its state's
 * scale, min_k (g_k / scale_k). That minimum is zero exactly when the first bound reaches its
 * limit, so the solver locates the first crossing as exactly as it located each bound's own
 * indicator; which bound it was is the one with the smallest scaled margin at the located
 * root (pneu_domain_crossed). A NaN margin makes the indicator NaN.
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
  double w;     /* the scaled margin is w·(y - limit): ±1/scale of the state (- for upper) */
} pneu_domain_bound;

typedef struct pneu_domain {
  int n;
  pneu_domain_bound b[PNEU_DOMAIN_MAX];
  int nroots; /* event indicators for the solver: 1 if there are bounds, else 0 */
} pneu_domain;

/** The bounds of circuit c's state vector (c initialised); returns their number. */
int pneu_domain_init(pneu_domain *d, const pneu_circuit *c);

/** The margin of each bound, g[0..n-1]: positive inside the domain, zero on a bound. */
void pneu_domain_indicators(const pneu_domain *d, const double *y, double *g);

/** The solver's event indicator g[0] (nroots of them): the smallest scaled margin. */
void pneu_domain_roots(const pneu_domain *d, const double *y, double *g);

/** The bound whose crossing the solver located: found[0] != 0 if the indicator crossed (the
 * root information), y the state at the root; the bound with the smallest scaled margin there,
 * -1 if the indicator did not cross. */
int pneu_domain_crossed(const pneu_domain *d, const double *y, const int *found);

/** Index of the first bound y breaks, or -1 if y is inside the domain. */
int pneu_domain_broken(const pneu_domain *d, const double *y);

/** "p1 > 0 Pa (absolute pressure)": bound k as text. */
void pneu_domain_describe(const pneu_domain *d, const pneu_circuit *c, int k, char *buf,
                          size_t size);

#endif
