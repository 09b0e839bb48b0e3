/* pneudrive optimal --valve-delays (cli/optimal_delays.c). */
#ifndef PNEU_CLI_OPTIMAL_DELAYS_H
#define PNEU_CLI_OPTIMAL_DELAYS_H

#include "cli.h"
#include "pneudrive/fit.h"

/** Parse a list of delays in ms, "A:B:STEP" or "A,B,C" (0 to 100 ms, at most PNEU_DELAY_MAX),
 * into out [s]; CLI_OK or CLI_USAGE with the message printed. */
int cli_parse_delays(const char *v, double *out, int *n);

/** The delay study of the drive p (pneu_optimal_delays): a table (unless quiet), JSON on
 * stdout (json) or into a->output, the plot into a->plot. */
int cli_optimal_delays(const pneu_params *p, const pneu_optimal_options *o, const double *delay,
                       int n, const cli_args *a, int json);

#endif
