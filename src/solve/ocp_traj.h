/*
 * One cycle of the direct method (src/solve/ocp_traj.c): the run of pneu_sim_run, driven step by
 * step so that the carriage's first rest is located and measured, and, for the costate
 * (src/solve/ocp_adjoint.c), the trajectory up to it stored with the modes in force.
 */
#ifndef PNEU_FIT_OCP_TRAJ_H
#define PNEU_FIT_OCP_TRAJ_H

#include "circuit/circuit.h"
#include "pneudrive/sim.h"

/** A located switch of the stored trajectory: at sample k (the state there), the modes before
 * (segment seg_before) and after (seg_after). */
typedef struct ocp_switch {
  double t;
  int k, seg_before, seg_after;
} ocp_switch;

/** The trajectory from A to the first rest: samples every dt (and at each switch, both sides
 * sharing the sample), seg[k] the modes in force on [t_k, t_k+1). */
typedef struct ocp_traj {
  int n;                 /* states */
  double dt;             /* [s] sample interval */
  int ns, cap;           /* samples */
  double *t, *y;         /* times, states (row-major, n per sample) */
  int *seg;              /* the segment in force after each sample */
  int nm, mcap;
  pneu_modes *m;         /* the modes of each segment */
  int nsw, swcap;
  ocp_switch *sw;        /* the switches, in time order */
} ocp_traj;

/** What a cycle gives the direct method. */
typedef struct ocp_cycle {
  int rested;        /* v fell to 0 after the carriage moved (the first rest) */
  double t_rest;     /* [s] its time */
  double x_rest;     /* [m] where */
  double margin;     /* [N] F_static + F_brake - |F| there: >= 0 the carriage sticks; < 0 it
                        slides on (back) and its stop, if any, comes later */
  double t_engaged;  /* [s] the brake engaged first (NaN: never) */
  int stopped;       /* at rest braked (pneu_result.stopped) */
  double t_stop, x_stop; /* [s], [m] as pneu_result */
  int valves_final;  /* as pneu_result */
  double error_held; /* [m] the worst x - X over the dwell (sampled as pneu_sim_run samples it) */
} ocp_cycle;

/** Free a trajectory's arrays (the struct itself is the caller's). */
PNEU_LAYER_API void pneu_ocp_traj_free(ocp_traj *tr);

/**
 * One cycle of q on sim (re-parametrised): as pneu_sim_run (the same steps, events, stop and
 * dwell), with the first rest measured. With tr (dt > 0 its sample interval) the run ends at the
 * first rest and stores the trajectory up to it (tr is emptied first).
 */
PNEU_LAYER_API pneu_status pneu_ocp_cycle_run(pneu_sim *sim, const pneu_params *q, ocp_traj *tr, ocp_cycle *out,
                          pneu_error *err);

/** The holding margin F_static + F_brake - |F| [N] of circuit c at y (its modes). */
double pneu_ocp_margin(const pneu_circuit *c, const double *y);

#endif
