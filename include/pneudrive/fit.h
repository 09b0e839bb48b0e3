/**
 * @file fit.h
 * Identification of unknown coefficients from bench measurements (NLopt).
 *
 * Bounded, derivative-free least squares: parameters are mapped to [0, 1] between their bounds,
 * BOBYQA (NLopt LN_BOBYQA) runs from several starting points (the first at the base values, the
 * others spread by a seeded quasi-random sequence), and the best result is kept. Two kinds of
 * measurements:
 *  - targets: cycle features (stage times, speeds, pressures; see pneu_fit_feature), each with a
 *    tolerance used as its weight: residual (model - value) / tol;
 *  - a trace: measured time series of some columns; the model is resampled (linear
 *    interpolation) at the measured instants; residual (model - measured) / scale / sqrt(N),
 *    scale = the column's measured range.
 * At the optimum the Jacobian of the residuals (finite differences) gives each parameter's
 * sensitivity and a 1-σ uncertainty from (JᵀJ)⁻¹ (scaled by the residual variance for traces).
 */
#ifndef PNEUDRIVE_FIT_H
#define PNEUDRIVE_FIT_H

#include <stddef.h>

#include "pneudrive/export.h"
#include "pneudrive/params.h"
#include "pneudrive/sim.h"
#include "pneudrive/status.h"

#ifdef __cplusplus
extern "C" {
#endif

#define PNEU_FIT_MAX_FREE 16
#define PNEU_FIT_MAX_TARGETS 64

/** A free parameter and its bounds (SI). */
typedef struct pneu_fit_free {
  char key[96]; /**< parameter key path: a real parameter of the table, or an instance's own,
                     netlist.NAME.KEY (pneu_param_lookup) */
  double lo;    /**< lower bound */
  double hi;    /**< upper bound, > lo */
  char unit[32]; /**< its SI unit, as pneu_fit_parse_free_in found it ("": the table's) */
} pneu_fit_free;

/** A target feature of the cycle. */
typedef struct pneu_fit_target {
  char feature[64]; /**< e.g. "steady.v_mean_m_s", "final.t_stop_s" (see pneu_fit_feature) */
  double value;     /**< target value, SI */
  double tol;       /**< tolerance (weight), SI, > 0 */
} pneu_fit_target;

/** A measured trace: n instants of ncols columns. */
typedef struct pneu_fit_data {
  size_t n;                 /**< number of instants */
  int ncols;                /**< number of fitted columns */
  int col[PNEU_COL_COUNT];  /**< trace column index of each fitted column */
  double scale[PNEU_COL_COUNT]; /**< residual scale of each column */
  double *t;                /**< [s] n instants, strictly increasing */
  double *v;                /**< n × ncols values, row-major */
} pneu_fit_data;

/** Options. */
typedef struct pneu_fit_options {
  int starts;       /**< number of BOBYQA starts (>= 1) */
  int max_evals;    /**< model evaluations per start */
  unsigned seed;    /**< seed of the start-point sequence */
  double xtol;      /**< stop when the normalised step is below this */
} pneu_fit_options;

/** Defaults: 6 starts, 300 evaluations each, seed 1, xtol 1e-6. */
PNEU_API pneu_fit_options pneu_fit_default_options(void);

/** Result. */
typedef struct pneu_fit_result {
  int n;                            /**< number of free parameters */
  double x0[PNEU_FIT_MAX_FREE];     /**< initial values (SI) */
  double x[PNEU_FIT_MAX_FREE];      /**< fitted values (SI) */
  double sigma[PNEU_FIT_MAX_FREE];  /**< 1-σ uncertainty (SI), NaN if not identifiable */
  double sensitivity[PNEU_FIT_MAX_FREE]; /**< |∂r/∂x|·(hi - lo): residual change over the range */
  double cost0;                     /**< cost (sum of squared residuals) at the base values */
  double cost;                      /**< cost at the optimum */
  int evals;                        /**< model evaluations */
  int failures;                     /**< evaluations where the simulation failed */
  pneu_params fitted;               /**< the base parameters with the fitted values */
} pneu_fit_result;

/** Called after each evaluation: eval number, its cost, best cost so far, best x (SI). */
typedef void (*pneu_fit_progress_fn)(void *user, int eval, double cost, double best,
                                     const double *x, int n);

/**
 * Identify the free parameters. Exactly one of (targets, ntargets > 0) and data must be given.
 * Each bound must lie inside the parameter's table range, and the base value inside the bounds
 * (else it is clipped).
 */
PNEU_API pneu_status pneu_fit(const pneu_params *base, const pneu_fit_free *free_params, int nfree,
                              const pneu_fit_target *targets, int ntargets,
                              const pneu_fit_data *data, const pneu_fit_options *opt,
                              pneu_fit_progress_fn progress, void *user, pneu_fit_result *res,
                              pneu_error *err);

/**
 * Value of a cycle feature. Names: "<stage>.<field>" with stage acceleration | steady |
 * deceleration | positioning | braking and field t_start_s | t_end_s | v_mean_m_s | v_max_m_s |
 * v_min_m_s | p1_end_Pa | p2_end_Pa | p1_mean_Pa | p2_mean_Pa | x_end_m; or "final.t_stop_s",
 * "final.x_stop_m", "final.error_m", "final.v_max_m_s", and the dwell's (pneu_result.positioned):
 * "final.positioned" (1 or 0), "final.error_held_m", "final.t_left_band_s" (present only if the
 * carriage left the band), "final.x_end_m". *present = 0 when the stage is absent.
 * Returns PNEU_EKEY for an unknown name.
 */
PNEU_API pneu_status pneu_fit_feature(const char *name, const pneu_trace *tr,
                                      const pneu_result *res, double *value, int *present);

/** Parse "key.path:lo:hi" (bounds may carry units: "valve.supply.d:4 mm:8 mm"): a key of the
 * parameter table. */
PNEU_API pneu_status pneu_fit_parse_free(const char *text, pneu_fit_free *out, pneu_error *err);

/** pneu_fit_parse_free for the drive p describes: a key of the table or an instance's own,
 * netlist.NAME.KEY (pneu_param_lookup: its unit and range are its type's). p NULL: the table
 * only. */
PNEU_API pneu_status pneu_fit_parse_free_in(const pneu_params *p, const char *text,
                                            pneu_fit_free *out, pneu_error *err);

/**
 * Load targets: {"targets": [{"feature": "...", "value": V, "tol": T}, ...]}; V and T numbers
 * (SI) or unit strings. Errors are located (file:line:column).
 */
PNEU_API pneu_status pneu_fit_load_targets(const char *path, pneu_fit_target *targets, int max,
                                           int *n, pneu_error *err);

/**
 * Load a measured trace (CSV with a header of column names as written by pneudrive, time_s
 * first or anywhere). `columns`: comma-separated names to fit (NULL: every known column present
 * except time_s and stage/mode). Non-monotonic time, NaN, missing columns and ragged rows are
 * located errors (file:line:column).
 */
PNEU_API pneu_status pneu_fit_load_trace(const char *path, const char *columns, pneu_fit_data *data,
                                         pneu_error *err);

PNEU_API void pneu_fit_data_free(pneu_fit_data *data);

/* ---- tuning of switching points ------------------------------------------------------- */

/** Tuning options. */
typedef struct pneu_tune_options {
  double accuracy; /**< [m] required positioning accuracy |x_stop - x_target| (ΔL_max) */
  int starts;      /**< COBYLA starts (>= 1) */
  int max_evals;   /**< model evaluations per start */
} pneu_tune_options;

/** Defaults: accuracy 0.5 mm, 4 starts, 200 evaluations each. */
PNEU_API pneu_tune_options pneu_tune_default_options(void);

/** Result of a tuning. */
typedef struct pneu_tune_result {
  int n;                          /**< number of tuned parameters */
  double x0[PNEU_FIT_MAX_FREE];   /**< initial values (SI) */
  double x[PNEU_FIT_MAX_FREE];    /**< tuned values (SI) */
  double t_stop0, error0;         /**< [s], [m] cycle time and positioning error before */
  double t_stop, error;           /**< [s], [m] after */
  int feasible;                   /**< 1 if the tuned cycle stops within the accuracy */
  int evals;                      /**< model evaluations */
  pneu_params tuned;              /**< the base parameters with the tuned values */
} pneu_tune_result;

/**
 * Shortest cycle at the required accuracy (the article's "further research": reduce the
 * duration and keep the positioning accurate): minimise the time at rest braked, t_stop, over
 * the free parameters (typically the switching points control.x_slow, control.x_brake, or a
 * throttle) subject to |x_stop - x_target| <= accuracy, with NLopt COBYLA from several starts.
 * Parameter sets that do not simulate, violate the consistency rules or never stop are
 * infeasible. progress may be NULL.
 */
PNEU_API pneu_status pneu_tune(const pneu_params *base, const pneu_fit_free *free_params, int nfree,
                               const pneu_tune_options *opt, pneu_fit_progress_fn progress,
                               void *user, pneu_tune_result *res, pneu_error *err);

/** Options of pneu_optimal. */
typedef struct pneu_optimal_options {
  double target;   /**< [m] target X (NaN: control.x_target of the parameters) */
  double accuracy; /**< [m] required accuracy ΔL_max, > 0 */
  int switches;    /**< bang-bang switches: 1 (AFE); 2..4 also searches the command with that
                        many switches and a free brake time (result .multi) */
  int tune_abcde;  /**< 1: also tune the trapezoid ABCDE at the same accuracy */
  int pmp;         /**< 1: the numerical maximum-principle check of the one-switch solution */
  int method;      /**< pneu_optimal_method: PNEU_OPTIMAL_BANG (default), PNEU_OPTIMAL_DIRECT
                        also the direct method (result .direct, .direct_cycle) */
} pneu_optimal_options;

/** How pneu_optimal searches the command of the proportional Р2. */
typedef enum pneu_optimal_method {
  PNEU_OPTIMAL_BANG = 0,  /**< bang-bang: one switch (AFE) and, with switches > 1, more */
  PNEU_OPTIMAL_DIRECT = 1 /**< also the direct method: the spool rate piecewise constant on N
                               intervals plus the brake time, single shooting, NLopt SLSQP
                               (src/fit/ocp_direct.c); starts from the multi-switch
                               command: with switches 2..4 that one, else the fastest
                               positioned of 2, 3 and 4 switches */
} pneu_optimal_method;

/** One trajectory's cycle, as found by pneu_optimal. */
typedef struct pneu_optimal_cycle {
  int feasible;      /**< 1 if it comes to rest braked within ±accuracy of the target and stays
                          there over the dwell (control.dwell, pneu_result.error_held) */
  double t_stop;     /**< [s] time at rest braked */
  double error;      /**< [m] x_stop - target */
  double error_held; /**< [m] the worst x - target over the dwell */
  double v_max;      /**< [m/s] peak speed */
  double t_switch;   /**< [s] afe: time of F; abcde: of B */
  double t_cmd_d;    /**< [s] time of the brake command D */
  double p1_max;     /**< [Pa] peak chamber 1 pressure (trace at sim.dt_out and the events) */
  double p2_max;     /**< [Pa] peak chamber 2 pressure */
  double air_kg;     /**< [kg] air drawn from the supply over the cycle (pneu_result.air_kg:
                          trapezoidal rule at the output instants and both sides of each event) */
  double air_nl;     /**< [l ANR] the same in normal litres (ISO 8778: 20 °C, 100 kPa,
                          ρ = PNEU_RHO_ANR) */
  double energy_J;   /**< [J] the least work to compress that air from the atmosphere to the
                          supply, isothermally at T_м: air_kg·R·T_м·ln(p_м/p_a) (forward stroke
                          and dwell; a real compressor needs more) */
  double cycle_air_kg;   /**< [kg] air drawn per full cycle: forward stroke, dwell, the return
                              stroke and the exhaust back to the start (pneu_result.cycle_air_kg,
                              the return accounted by src/circuit/cycleair.c) */
  double cycle_air_nl;   /**< [l ANR] the same in normal litres */
  double cycle_energy_J; /**< [J] its least compression work, as energy_J */
  double cycle_exhaust_kg; /**< [kg] air exhausted per full cycle (= cycle_air_kg up to the
                                forward stroke's quadrature) */
  /** [m] change of the final error x_stop - target for +1 % of each unknown with the command
   * kept (afe: the same F; abcde: the same B, D): carriage.mass, gas.p_supply, the friction
   * (k_visc, F_coulomb, F_static together), carriage.F_ext (PNEU_SENS_*); NaN if the perturbed
   * drive does not come to rest */
  double sens[4];
  pneu_params params;/**< the parameters of the cycle (afe: x_switch set; abcde: tuned) */
} pneu_optimal_cycle;

/** The schemes of pneu_optimal_delays, in the order of pneu_delay_point.t. */
enum { PNEU_DELAY_ABCDE = 0,     /**< the trapezoid, its on/off Р2 a solenoid valve */
       PNEU_DELAY_ABCDE_STEPPER, /**< the trapezoid, its Р2 moved by the stepper */
       PNEU_DELAY_AFE,           /**< the one-switch bang-bang command */
       PNEU_DELAY_MULTI,         /**< the multi-switch command (pneu_optimal_options.switches) */
       PNEU_DELAY_SCHEMES };
/** Most delays of one study. */
#define PNEU_DELAY_MAX 64

/** One delay of pneu_optimal_delays. */
typedef struct pneu_delay_point {
  double delay;                     /**< [s] control.valve.delay */
  double t[PNEU_DELAY_SCHEMES];     /**< [s] each scheme's best cycle time at rest, positioned
                                         (NaN: none found) */
  int feasible[PNEU_DELAY_SCHEMES]; /**< 1 if a positioned command was found */
} pneu_delay_point;

/** Name of scheme i ("abcde_solenoid", "abcde_stepper", "afe", "multi"); NULL out of range. */
PNEU_API const char *pneu_delay_scheme_name(int i);

/**
 * The cycle time as a function of the on/off valves' switching delay (src/fit/optimal_delay.c):
 * for each of the n delays (0 to 0.1 s, n <= PNEU_DELAY_MAX) the schemes of pneu_optimal are
 * searched again with control.valve.delay set (control.valve.tau as in p): the trapezoid with
 * a solenoid and with a stepper-driven Р2 (control.valve.r2), the one-switch AFE and, with
 * opt->switches >= 2, the multi-switch command. A scheme without a positioned command at a
 * delay is infeasible there; an error at the first delay is returned.
 */
PNEU_API pneu_status pneu_optimal_delays(const pneu_params *p, const pneu_optimal_options *opt,
                                         const double *delay, int n, pneu_delay_point *out,
                                         pneu_error *err);

/** The unknowns of pneu_optimal_cycle.sens. */
enum { PNEU_SENS_MASS = 0, PNEU_SENS_P_SUPPLY, PNEU_SENS_FRICTION, PNEU_SENS_F_EXT,
       PNEU_SENS_COUNT };
/** Name of unknown i ("mass", "p_supply", "friction", "F_ext"); NULL out of range. */
PNEU_API const char *pneu_sens_name(int i);

/** Needles of the maximum-principle check: before F, after F (on the braking arc), in all. */
#define PNEU_PMP_BEFORE 10
#define PNEU_PMP_AFTER 18
#define PNEU_PMP_POINTS (PNEU_PMP_BEFORE + PNEU_PMP_AFTER)

/**
 * The numerical check of Pontryagin's maximum principle for the one-switch AFE (pneu_optimal,
 * src/fit/optimal.c): the switching function σ(s) = H(+1) - H(-1) along the solution, measured
 * by needle variations of the command (u replaced by the other value on [s, s + eps], one run
 * each) of the adjoined cost J = t_stop + mu·(x_stop - target), mu from dJ/dt_F = 0. PMP holds
 * if σ < 0 before F and σ > 0 after: one sign change, at F.
 */
typedef struct pneu_optimal_pmp {
  int n;                         /**< needles evaluated */
  double s[PNEU_PMP_POINTS];     /**< [s] their start times */
  double sigma[PNEU_PMP_POINTS]; /**< [1] σ(s): s of J per s of needle */
  double eps;                    /**< [s] needle width */
  double mu;                     /**< [s/m] multiplier of the accuracy constraint */
  int violations;                /**< needles that lower J (σ of the wrong sign) */
  int sign_changes;              /**< sign changes of σ (needles with |δJ| <= 1e-7 s not counted;
                                      no needle within 2 eps of F, where σ passes through 0) */
  double t_change;               /**< [s] where σ first changes sign (NaN: never) */
  int holds;                     /**< 1: no violation and one sign change */
} pneu_optimal_pmp;

/** Largest N of the direct method (the 1 + N rate points fill a PNEU_TABLE_MAX table: N <= 15),
 * its refinement levels (N = 2, 4, 8 or 3, 6, 12 from the multi-switch start; on the reference
 * drive the time has converged within 1 ms at the second), the switching function's points in
 * the result. */
#define PNEU_OCP_NMAX (PNEU_TABLE_MAX - 1)
#define PNEU_OCP_LEVELS 3
#define PNEU_OCP_SIGMA 160
/** SLSQP evaluations (each a value and a forward-difference gradient) per level and start. */
#define PNEU_OCP_MAXEVAL 25
/** [s] the sample interval of the trajectory the costate is integrated on (src/fit/ocp_adjoint.c). */
#define PNEU_OCP_DT_COSTATE 2e-5

/**
 * The direct method's solution (pneu_optimal, method direct; src/fit/ocp_direct.c): the spool
 * rate s = +1 from A to t0, then N intervals of free lengths h[k] with the rates rate[k]
 * (fractions of the stepper's maximum, control.strategy rate), then the brake D with u = 0 at
 * t_brake = t0 + Σh (or at v = 0 after the last interval if earlier). Single shooting on the
 * full model, SLSQP, forward-difference gradients; N starts at the multi-switch command's
 * switches (its command exactly) and is doubled (each interval split in two) until the time
 * changes by at most 1 ms.
 */
typedef struct pneu_optimal_direct {
  int feasible;              /**< a positioned command was found */
  int converged;             /**< the last two levels agree within 1 ms */
  int n;                     /**< N of the answer */
  double t;                  /**< [s] t_ocp: its cycle time at rest */
  double t0, t_grid, t_brake;/**< [s] the grid's start, its length, the brake command */
  double h[PNEU_OCP_NMAX];   /**< [s] the N intervals' lengths */
  double rate[PNEU_OCP_NMAX];/**< [1] their rates */
  int levels;                /**< refinement levels solved */
  int level_n[PNEU_OCP_LEVELS];
  double level_t[PNEU_OCP_LEVELS]; /**< [s] the time found at each level */
  int level_cycles[PNEU_OCP_LEVELS]; /**< model runs of each level */
  int start_multi;           /**< 1: the first start was the multi-switch command, 0: AFE */
  double t_second;           /**< [s] the time from the second start (the one-switch AFE on the
                                  final grid); the answer is the better of the two */
  int second_better;         /**< 1 if the second start gave the answer */
  int second_cycles;         /**< model runs of the second start */
  int grad_n;                /**< variables of the gradient check (2N + 1) */
  double grad_fd[2 * PNEU_OCP_NMAX + 1]; /**< ∂t_rest/∂z at the answer, z = (t0, h_1..h_N,
                                              s_1..s_N), by forward differences as the search
                                              takes them (s/s for a time; s for a rate) */
  double grad_cd[2 * PNEU_OCP_NMAX + 1]; /**< the same by central differences */
  double grad_err;           /**< |fd - cd| / |cd| (2-norms) */
  double grad_adj[2 * PNEU_OCP_NMAX + 1]; /**< the same from the costate (src/fit/ocp_adjoint.c) */
  double adj_err;            /**< |adj - cd| / |cd| (2-norms) */
  double grad_cd_margin[2 * PNEU_OCP_NMAX + 1]; /**< [N per unit of z] ∂m/∂z of the holding
                                                     margin, central differences */
  double grad_adj_margin[2 * PNEU_OCP_NMAX + 1]; /**< the same from the costate */
  double adj_err_margin;     /**< |adj - cd| / |cd| of the margin (2-norms) */
  double margin;             /**< [N] the holding margin at the answer's first rest */
  double mu;                 /**< [s/m] multiplier of the band at the answer (L = t + μ·(x - X)
                                  - μ_m·m), 0 if the band is not active */
  double mu_margin;          /**< [s/N] multiplier of the holding margin, 0 if not active */
  int sigma_n;               /**< switching-function points (of the costate's samples) */
  double sigma_eps;          /**< [s] the costate's sample interval */
  double sigma_t[PNEU_OCP_SIGMA];    /**< [s] their times */
  double sigma[PNEU_OCP_SIGMA];      /**< [1] σ = ∂H/∂s = r·λ_u of L (seconds of L per unit
                                          of rate and second), from the costate */
  double sigma_rate[PNEU_OCP_SIGMA]; /**< [1] the spool's rate there (0 where it does not move
                                          at a rate of the grid: σ has no effect) */
  int sigma_agree;           /**< points where the spool moves and s = -sign σ (|σ| > 5 % of
                                  its largest): the minimum principle's sign */
  int sigma_violate;         /**< points where it moves against it */
  int check_cycles;          /**< model runs of the gradient check and the switching function */
  int cycles;                /**< model runs of the direct method in all */
} pneu_optimal_direct;

/** Result of pneu_optimal. */
typedef struct pneu_optimal_result {
  double target, accuracy;
  double x_switch;         /**< [m] the switch F of the one-switch optimum */
  double aim;              /**< [m] rest position aimed at: target - 0.9·accuracy (the
                                shortest cycle rests at the near edge of the band) */
  int evals;               /**< AFE model runs of the search */
  int abcde_evals;         /**< ABCDE model runs of its tuning */
  pneu_optimal_cycle afe, abcde;
  /* switches >= 2: the bang-bang command u = +1, -1, +1, ... with `switches` switches at
   * t_switches and the brake D (u = 0) at t_brake or when v falls to 0 after the last switch,
   * whichever comes first (strategy profile, control.t_brake), searched by NLopt COBYLA on the
   * full model: minimum t_stop with |x_stop - target| <= 0.9·accuracy, started from the
   * one-switch optimum and two other starts */
  int switches;            /**< as asked */
  double t_switches[4];    /**< [s] the switch times of .multi */
  double t_brake;          /**< [s] its brake command time (control.t_brake) */
  int multi_evals;         /**< model runs of that search */
  int one_switch_optimal;  /**< 1 if no command with more switches was found faster than
                                the one-switch AFE by more than 1 ms */
  double t_multi_tried[4]; /**< [s] method direct without switches >= 2: the multi-switch
                                command of each N = 2..4 searched (index N - 1), .multi the
                                fastest positioned one, the direct method's start; NaN where
                                not searched or not positioned */
  pneu_optimal_cycle multi;
  pneu_optimal_pmp pmp;    /**< the maximum-principle check (options.pmp) */
  pneu_optimal_direct direct;       /**< method direct: the direct method's solution */
  pneu_optimal_cycle direct_cycle;  /**< ... and its cycle */
  int cycles;              /**< model runs (cycles) of the whole pneu_optimal call */
} pneu_optimal_result;

/** Defaults: target from the parameters, accuracy 0.5 mm, one switch, ABCDE tuned. */
PNEU_API pneu_optimal_options pneu_optimal_default_options(void);

/**
 * The minimum-time bang-bang command AFE of Fig. 1 for the drive p (strategy afe, switch at a
 * position): the switch F is found by a bracketed root search (Illinois regula falsi) of
 * x_stop(x_F) = target - 0.9·accuracy on the full model, the earliest rest within the band
 * (x_stop grows with x_F, and so does the time). With tune_abcde the trapezoid (strategy abcde,
 * the reference netlist, free control.x_slow B and control.x_brake D) is tuned for the same
 * aim: for each B, D by the same root search; B at its bound target - 31 mm unless a step of
 * 2 mm inside is faster or no D rests within the band there, else by golden section over B's
 * range (src/fit/optimal.c). With switches 2..4 also the multi-switch command (.multi). Errors: target
 * outside the stroke, accuracy <= 0, switches outside 1..4, a drive that cannot reach the
 * target (PNEU_ERANGE / PNEU_ECONSIST).
 */
PNEU_API pneu_status pneu_optimal(const pneu_params *p, const pneu_optimal_options *opt,
                                  pneu_optimal_result *res, pneu_error *err);

#ifdef __cplusplus
}
#endif
#endif
