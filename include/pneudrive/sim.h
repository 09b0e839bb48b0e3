/**
 * @file sim.h
 * Simulating a positioning cycle: the hybrid (continuous + discrete) drive model integrated by
 * SUNDIALS (CVODE BDF or ARKODE ERK Dormand–Prince 5(4)), every switch located by root finding.
 *
 * Usage:
 *   pneu_sim *sim; pneu_sim_create(&sim, &params, &err);
 *   pneu_trace tr; pneu_trace_init(&tr);
 *   pneu_result res; pneu_sim_run(sim, &tr, &res, &err);
 *   ... pneu_trace_free(&tr); pneu_sim_destroy(sim);
 * A pneu_sim may be run many times (and re-parametrised with pneu_sim_set_params) without
 * reallocating solver memory.
 */
#ifndef PNEUDRIVE_SIM_H
#define PNEUDRIVE_SIM_H

#include <math.h>
#include <stddef.h>

#include "pneudrive/export.h"
#include "pneudrive/params.h"
#include "pneudrive/status.h"
#include "pneudrive/trace.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Integration method. */
typedef enum pneu_solver {
  PNEU_SOLVER_BDF = 0, /**< CVODE variable-order BDF with Newton iteration (stiff, default) */
  PNEU_SOLVER_RK45 = 1 /**< ARKODE ERKStep Dormand–Prince 5(4), the article's variable-step RK */
} pneu_solver;

/** Solver statistics of one run. */
typedef struct pneu_stats {
  long steps;        /**< internal time steps */
  long rhs_evals;    /**< right-hand side evaluations (including for finite-difference Jacobians) */
  long jac_evals;    /**< Jacobian evaluations */
  long lin_setups;   /**< linear solver setups */
  long err_fails;    /**< local error test failures */
  long nl_iters;     /**< nonlinear iterations */
  long nl_fails;     /**< nonlinear convergence failures */
  long root_evals;   /**< root function evaluations */
  long events;       /**< located events (solver restarts) */
} pneu_stats;

/** Summary of one run. */
typedef struct pneu_result {
  int stopped;        /**< 1 if the carriage came to rest braked before t_end */
  double t_stop;      /**< [s] time it came to rest braked (NaN if not) */
  double x_stop;      /**< [m] position at rest, at t_stop (or at the end if not stopped) */
  double x_target;    /**< [m] target coordinate */
  double error;       /**< [m] x_stop - x_target */
  double v_max;       /**< [m/s] maximum speed at the output instants and events (without a
                           trace: at the events and the end only) */
  double t_end;       /**< [s] last simulated time */
  double t_cmd[5];    /**< [s] time of command A, B, C, D and of the stop (NaN if never) */
  /* The dwell (control.dwell): after the stop the run goes on with the valves as the
   * controller leaves them, to t_stop + max(sim.t_hold, control.dwell) (a dwell longer than the
   * hold is simulated even past sim.t_end); x is sampled at every output instant and event. */
  int positioned;     /**< 1 if at rest braked with every valve in its final state (valves_final)
                           and within ±control.accuracy of the target from t_stop to the end of
                           the dwell */
  int valves_final;   /**< 1 if at the stop the brake was commanded and the supply and drain
                           shut (the trapezoid's C issued; at the circuit level and with the
                           proportional Р2 they come with D): nothing left to change */
  double error_held;  /**< [m] x - x_target of the largest magnitude from t_stop to the end of
                           the dwell (= error if the carriage holds; NaN if not stopped) */
  double t_left_band; /**< [s] when |x - x_target| first exceeded control.accuracy after the
                           stop, linear between samples (t_stop if it rests outside; NaN if it
                           stays inside or never stops) */
  double x_end;       /**< [m] position at the end of the run */
  pneu_stats stats;   /**< solver statistics */
  /* The air balance of the run (to the stop plus sim.t_hold, or t_end), with a trace only (NaN
   * without): the supply's and the atmosphere's mass flows integrated by the trapezoidal rule
   * over the points the event loop stops at, i.e. every output instant (sim.dt_out) and both
   * sides of every event (the flow before and after the switch), so a valve that switches
   * leaves no error of its own; the error is O(dt_out²). */
  double air_kg;      /**< [kg] air drawn from the supply P_м */
  double exhaust_kg;  /**< [kg] air let out to the atmosphere */
  double gas_kg[2];   /**< [kg] gas in all the chambers at the start and at the end: mass is
                           conserved, gas_kg[1] - gas_kg[0] = air_kg - exhaust_kg */
  /* The full machine cycle (src/circuit/cycleair.c): the return stroke and the exhaust back
   * to the start state accounted, not simulated: the drive returns pneumatically (Р2 in its
   * other position, chamber 2 supplied; the article's two throttle check valves ДР1, ДР2 meter
   * both directions) and rests at x_init with chamber 2 at p_м and T_м, then every chamber
   * goes back to its start content. NaN without a trace. */
  double return_air_kg;    /**< [kg] supply air of the return: p_м·W2(x_init)/(R·T_м) less
                                chamber 2's content at the end (0 if it holds more) */
  double cycle_air_kg;     /**< [kg] air drawn per full cycle: air_kg + return_air_kg */
  double cycle_exhaust_kg; /**< [kg] air exhausted per full cycle: exhaust_kg + gas_kg[1] +
                                return_air_kg - gas_kg[0] (the start state restored) */
} pneu_result;

/** The error a tuner or a study judges a cycle by: the worst x - x_target over the dwell
 * (error_held) of a cycle at rest with its valves final; NaN if it never came to rest or its
 * valves were not final at the stop (then no dwell proves it stays). */
static inline double pneu_result_held_error(const pneu_result *r) {
  return r->stopped && r->valves_final ? r->error_held : (double)NAN;
}

/** 1 if the cycle is positioned within ±accuracy: at rest, valves final, and within the band
 * over the whole dwell (pneu_result.positioned with the caller's accuracy). */
static inline int pneu_result_within(const pneu_result *r, double accuracy) {
  const double e = pneu_result_held_error(r);
  return e <= accuracy && e >= -accuracy;
}

typedef struct pneu_sim pneu_sim; /**< opaque simulator (owns SUNDIALS memory) */

/** Create a simulator for parameters p (validated first). */
PNEU_API pneu_status pneu_sim_create(pneu_sim **out, const pneu_params *p, pneu_error *err);

/** Replace the parameters (same model level keeps solver memory; otherwise it is rebuilt). */
PNEU_API pneu_status pneu_sim_set_params(pneu_sim *sim, const pneu_params *p, pneu_error *err);

/**
 * Run one cycle from the initial state to the stop (plus sim.t_hold) or to sim.t_end.
 * trace may be NULL (no recording: fastest). On solver failure err names the time, the solver's
 * reason, the controller phase and the state vector with names and units; trace keeps the rows
 * up to the failure.
 */
PNEU_API pneu_status pneu_sim_run(pneu_sim *sim, pneu_trace *trace, pneu_result *res,
                                  pneu_error *err);

/** Destroy (NULL is fine). */
PNEU_API void pneu_sim_destroy(pneu_sim *sim);

/**
 * The trace columns of the simulator's netlist (what pneu_sim_run gives its trace): the
 * standard columns PNEU_COL_*, then, for each chamber without a standard column, its pressure
 * "p<name>_Pa" and, with the energy balance, its temperature "T<name>_K". Writes at most max
 * into out and returns the number written; with out NULL (or max 0) returns how many there are.
 */
PNEU_API int pneu_sim_columns(const pneu_sim *sim, pneu_column_info *out, int max);

/** Name of a solver ("bdf", "rk45"). */
PNEU_API const char *pneu_solver_name(pneu_solver s);

#ifdef __cplusplus
}
#endif
#endif
