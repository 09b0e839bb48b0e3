/* Private: cycle features from a report analysed once (fit.c evaluates many per cycle). */
#ifndef PNEU_FIT_FEATURES_H
#define PNEU_FIT_FEATURES_H

#include "pneudrive/fit.h"
#include "pneudrive/report.h"

/** pneu_fit_feature with the trace's report already analysed (rep NULL: stages absent). */
pneu_status pneu_fit_feature_of(const char *name, const pneu_trace *tr, const pneu_report *rep,
                                const pneu_result *res, double *value, int *present);

#endif
