/*
 * Co-simulation's integrator: CVODE (BDF, Newton, dense LU with difference-quotient Jacobian)
 * over the model-exchange functions of include/pneudrive/model.h, with root finding on the
 * model's event indicators and the event update at every located root, after which CVODE
 * restarts (the pattern of pneu_sim_run, src/solve/sim.c). SUNDIALS types stay in this layer.
 * Internal: the FMU (src/fmu/) links it from the static library.
 */
#ifndef PNEU_SOLVE_MODEL_CVODE_H
#define PNEU_SOLVE_MODEL_CVODE_H

#include "pneudrive/model.h"

typedef struct pneu_model_cvode pneu_model_cvode;

/** An integrator for m with relative tolerance rtol, absolute tolerances atol times each
 * state's nominal and a maximum step (0: none). Holds no reference to globals. */
pneu_status pneu_model_cvode_create(pneu_model_cvode **out, pneu_model *m, double rtol,
                                    double atol, double max_step, pneu_error *err);

/** (Re)start at (t, y): after the initial state, an input or a parameter change, an event. */
pneu_status pneu_model_cvode_restart(pneu_model_cvode *s, double t, const double *y,
                                     pneu_error *err);

/**
 * Integrate from the last restart or advance to t_to (never beyond: a stop time), handling
 * every event located on the way (pneu_model_event_update, then a restart). y receives the
 * state at t_to; *events (may be NULL) the number of event updates done. On failure err names
 * the time and CVODE's reason.
 */
pneu_status pneu_model_cvode_advance(pneu_model_cvode *s, double t_to, double *y, int *events,
                                     pneu_error *err);

void pneu_model_cvode_destroy(pneu_model_cvode *s);

#endif
