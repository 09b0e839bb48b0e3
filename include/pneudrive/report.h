/**
 * @file report.h
 * The five-stage report: the article's stages of a positioning cycle (docs/model.md §1, the
 * article's Discussion) detected from a trace and its events, with per-stage statistics.
 *
 * Stages and how their boundaries are found (t_B, t_D: commands B and D; t_stop: the carriage
 * at rest braked; t_last: the last row):
 *   acceleration  t = 0 (command A) until the speed settles onto its plateau;
 *   steady        from there until command B;
 *   deceleration  from t_B until the speed settles onto the positioning plateau;
 *   positioning   from there until command D;
 *   braking       from t_D until t_stop (or t_last if the carriage never stops).
 *
 * Settling criterion (both transients, explicit in pneu_report_options): among the rows of the
 * transient's window [w0, w1) (acceleration: [0, first of t_B, t_D, t_stop, t_last];
 * deceleration: [t_B, first of t_D, t_stop, t_last]; the row at w1 itself is left out, as it is
 * recorded after the next command) find the steepest row, the maximum of a (acceleration) or
 * the minimum of a (deceleration). The speed has settled at the first row time t_s at or after
 * it for which every row of the window in [t_s, t_s + t_settle] has |a| <= a_settle, with
 * t_s + t_settle <= w1 (the hold must fit in the window). a is the trace's acceleration column
 * (where it is not finite, a central difference of v). If no such row exists the transient
 * lasts its whole window and the following plateau stage is absent. If the steepest a itself
 * is <= a_settle there is no transient: it has zero length and the plateau starts at w0.
 *
 * A stage the cycle never reaches is absent (present = 0, numbers NaN): deceleration and
 * positioning without B, braking without D, a plateau that never settled. Present stages are
 * contiguous: each starts where the previous present one ended.
 *
 * Pure analysis: no allocation that outlives a call, no I/O, no printing.
 */
#ifndef PNEUDRIVE_REPORT_H
#define PNEUDRIVE_REPORT_H

#include "pneudrive/export.h"
#include "pneudrive/sim.h"
#include "pneudrive/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/** The article's five stages, in cycle order. */
typedef enum pneu_stage {
  PNEU_STAGE_ACCEL = 0,       /**< "acceleration" */
  PNEU_STAGE_STEADY = 1,      /**< "steady" */
  PNEU_STAGE_DECEL = 2,       /**< "deceleration" */
  PNEU_STAGE_POSITIONING = 3, /**< "positioning" */
  PNEU_STAGE_BRAKING = 4,     /**< "braking" */
  PNEU_STAGE_COUNT = 5
} pneu_stage;

/** Name of a stage ("acceleration", ...); NULL if out of range. */
PNEU_API const char *pneu_stage_name(int stage);

/** Parameters of the settling criterion. */
typedef struct pneu_report_options {
  double a_settle; /**< [m/s²] |a| at or below which the speed counts as settled, default 1.0 */
  double t_settle; /**< [s] how long |a| must stay at or below a_settle, default 0.02 */
} pneu_report_options;

/** Defaults: a_settle = 1 m/s², t_settle = 20 ms (speed drifts by <= 0.02 m/s over the hold). */
PNEU_API void pneu_report_default_options(pneu_report_options *opt);

/** Statistics of one stage (SI; NaN when absent). */
typedef struct pneu_stage_report {
  int present;    /**< 1 if the cycle reached this stage */
  double t_start; /**< [s] */
  double t_end;   /**< [s] */
  double v_mean;  /**< [m/s] time-weighted mean speed, ∫v dt / (t_end - t_start) */
  double v_max;   /**< [m/s] */
  double v_min;   /**< [m/s] */
  double p1_end;  /**< [Pa abs] chamber 1 pressure at t_end */
  double p2_end;  /**< [Pa abs] chamber 2 pressure at t_end */
  double x_end;   /**< [m] carriage position at t_end */
} pneu_stage_report;

/** The report of one cycle. */
typedef struct pneu_report {
  pneu_stage_report stage[PNEU_STAGE_COUNT];
  double t_B;      /**< [s] command B (NaN if never) */
  double t_D;      /**< [s] command D (NaN if never) */
  int stopped;     /**< 1 if the carriage came to rest braked */
  double t_stop;   /**< [s] time at rest braked (NaN if never) */
  double x_stop;   /**< [m] position at t_stop, else at the last row */
  double t_last;   /**< [s] time of the last row */
  pneu_report_options options; /**< the criterion used */
} pneu_report;

/**
 * Detect the stages of tr (rows in non-decreasing time, events as recorded by pneu_sim_run or
 * recovered by pneu_trace_read_csv; without events the commands are taken from the stage
 * column). opt NULL: defaults. Fails (PNEU_EINVAL) on an empty trace, decreasing time or
 * invalid options.
 */
PNEU_API pneu_status pneu_report_analyse(const pneu_trace *tr, const pneu_report_options *opt,
                                         pneu_report *rep, pneu_error *err);

/**
 * Write the report as JSON to `path` atomically:
 *   {"stages":[{"name","present","t_start_s","t_end_s","v_mean_m_s","v_max_m_s","v_min_m_s",
 *               "p1_end_Pa","p2_end_Pa","x_end_m"}, ...],          (absent: numbers null)
 *    "final":{"t_stop_s","x_stop_m","x_target_m","error_m",
 *             "positioned","error_held_m","t_left_band_s","x_end_m","t_end_s"},  (with res)
 *    "solver":{"steps","rhs_evals","events"}}
 * "final" and "solver" come from res (NULL: from the report where known, else null).
 */
PNEU_API pneu_status pneu_report_write_json(const pneu_report *rep, const pneu_result *res,
                                            const char *path, pneu_error *err);

/**
 * pneu_report_write_json in the unit set `units` (pneu_unit_set, pneudrive/io.h): in
 * engineering each key in m or Pa is renamed and converted as the trace CSV's columns are
 * ("x_end_mm", "p1_end_bar", with gauge "p1_end_barg" relative to p_atm [Pa]); times, speeds
 * and masses stay SI. Both sets add a block "units": {"set", "pressure_reference", "length",
 * "pressure", "time", "speed", "mass", "p_atm" and "p_atm_unit" (the gauge reference, in the
 * set's absolute pressure unit; pneu_report_write_json, which does not know it, leaves them
 * out)} naming the unit of each kind of key (every key's suffix names it too).
 */
PNEU_API pneu_status pneu_report_write_json_units(const pneu_report *rep, const pneu_result *res,
                                                  const char *path, int units, int gauge,
                                                  double p_atm, pneu_error *err);

#ifdef __cplusplus
}
#endif
#endif
