/* The direct method of pneu_optimal (src/fit/ocp_direct.c), called by src/fit/optimal.c. */
#ifndef PNEU_FIT_OCP_DIRECT_H
#define PNEU_FIT_OCP_DIRECT_H

#include "pneudrive/fit.h"

/** The direct method on the drive of res->afe.params, started from res's bang-bang results
 * (the one-switch AFE, and the multi-switch command if res->switches > 1): fills res->direct
 * and res->direct_cycle.params (the cycle's other fields are the caller's). */
pneu_status pneu_optimal_direct_search(pneu_optimal_result *res, pneu_error *err);

#endif
