/* Internal controls of the simulator (src/solve/sim.c), for tests and benchmarks; not public. */
#ifndef PNEU_SOLVE_SIM_INTERNAL_H
#define PNEU_SOLVE_SIM_INTERNAL_H

#include "pneudrive/sim.h"

/**
 * Use (on = 1) or not (on = 0) the fast kernels of src/solve/fast_kernels.c in place of
 * SUNDIALS' own serial vector, dense matrix and dense LU operations; rebuilds the solver. A
 * simulator uses them by default when the library is built with PNEU_FAST_KERNELS. Returns
 * PNEU_EINVAL for on = 1 in a build without them (nothing changed).
 */
pneu_status pneu_sim_use_fast_kernels(pneu_sim *sim, int on, pneu_error *err);

/** 1 if the library was built with the fast kernels (PNEU_FAST_KERNELS). */
int pneu_sim_fast_kernels_built(void);

/* ---- stepping: the solver driven from outside, for src/solve/step.c ------------------------ */

struct pneu_circuit;
struct pneu_event;

/** The simulator's circuit (its modes and commands may be changed between pneu_sim_step_to
 * calls; then restart with pneu_sim_step_restart). */
struct pneu_circuit *pneu_sim_circuit(pneu_sim *sim);

/** The simulator's state vector (length: the circuit's layout n). */
double *pneu_sim_state(pneu_sim *sim);

/** The solver statistics since the first restart. */
void pneu_sim_stats(pneu_sim *sim, pneu_stats *out);

/**
 * Restart the integrator at (t, state): after the initial state (first = 1: statistics and
 * failure memory cleared) or after the circuit's modes changed between steps (a command: an
 * event at the step boundary). Checks the state's physical domain first.
 */
pneu_status pneu_sim_step_restart(pneu_sim *sim, double t, int first, pneu_error *err);

/** Called for each event located inside a step. */
typedef void (*pneu_sim_event_fn)(void *ud, const struct pneu_event *ev);

/**
 * Integrate from *t to tout (> *t), every switch inside located by the root finder, handled by
 * the circuit and followed by a restart; *t = tout on success, the time reached on failure.
 */
pneu_status pneu_sim_step_to(pneu_sim *sim, double *t, double tout, pneu_sim_event_fn on_event,
                             void *ud, pneu_error *err);

#endif
