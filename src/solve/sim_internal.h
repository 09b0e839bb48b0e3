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

#endif
