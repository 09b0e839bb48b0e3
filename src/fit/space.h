/* Private: the search space of fit and tune — free parameters mapped to [0, 1]^n. */
#ifndef PNEU_FIT_SPACE_H
#define PNEU_FIT_SPACE_H

#include "pneudrive/fit.h"

/**
 * Check the free parameters (real, not given twice, bounds increasing and inside the table
 * range) and resolve them in base (pneu_param_lookup: a key of the table or an instance's own,
 * netlist.NAME.KEY): info[j] (its key fr[j].key), the base values x0[j] and their normalised
 * u0[j] (clipped).
 */
pneu_status pneu_space_resolve(const pneu_params *base, const pneu_fit_free *fr, int n,
                               pneu_param_info *info, double *x0, double *u0,
                               pneu_error *err);

/**
 * PNEU_OK if [lo, hi] (SI) is increasing and inside in's range; else the message naming key, the
 * unit, the range in SI and in the display unit, and the bounds in the display unit when they fit
 * there ("did you mean 250mm:360mm?").
 */
pneu_status pneu_space_check_bounds(const pneu_param_info *in, const char *key, double lo,
                                    double hi, pneu_error *err);

/**
 * A value typed for parameter in on the command line (a bound of --free/--vary/--disturb, a
 * normal mean), "<number> <unit>" or a bare SI number, read as p's file reads its values: a
 * pressure that may be gauge (PNEU_PARAM_GAUGE_OK) takes its own gauge marks ("6 barg",
 * "5 bar gauge") with p's gas.p_atm, and under sim.pressure_reference = gauge an unmarked one,
 * a bare number included, is gauge too. level 0 (a spread, a sigma): never gauge. p NULL:
 * absolute, p_atm 101325 Pa. PNEU_EUNIT with the converter's message.
 */
pneu_status pneu_space_value(const pneu_params *p, const pneu_param_info *in, const char *text,
                             int level, double *out, pneu_error *err);

/** base with each free parameter j set to lo_j + u_j (hi_j - lo_j). */
void pneu_space_apply(const pneu_params *base, const pneu_fit_free *fr,
                      const pneu_param_info *info, int n, const double *u,
                      pneu_params *out);

#endif
