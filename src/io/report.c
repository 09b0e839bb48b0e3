/*
 * The five-stage report (include/pneudrive/report.h): the article's stages of a cycle detected
 * from a trace and its events. Pure analysis: reads the trace, fills the report, nothing else.
 *
 * Boundaries come from two sources: commands B and D and the stop are events (exact times
 * located by the solver); the ends of the two speed transients (acceleration, deceleration)
 * are found by the settling criterion documented in report.h: from the steepest row of the
 * transient on, the first row after which |a| stays <= a_settle for t_settle.
 *
 * Statistics treat v, p1, p2 and x as piecewise linear between rows, so stage boundaries that
 * fall between rows are interpolated and the mean speed is the exact trapezoidal integral.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "pneudrive/trace.h"
#include "pneudrive/report.h"

static const char *const stage_names[PNEU_STAGE_COUNT] = {"acceleration", "steady",
                                                          "deceleration", "positioning",
                                                          "braking"};

const char *pneu_stage_name(int stage) {
  return stage >= 0 && stage < PNEU_STAGE_COUNT ? stage_names[stage] : NULL;
}

void pneu_report_default_options(pneu_report_options *opt) {
  if (!opt) return;
  opt->a_settle = 1.0;
  opt->t_settle = 0.02;
}

static double col(const pneu_trace *tr, size_t i, int c) { return pneu_trace_row(tr, i)[c]; }

/* Acceleration at row i: the trace's column, else a finite difference of v. */
static double accel(const pneu_trace *tr, size_t i) {
  double a = col(tr, i, PNEU_COL_A);
  if (isfinite(a)) return a;
  size_t lo = i > 0 ? i - 1 : i, hi = i + 1 < tr->rows ? i + 1 : i;
  double dt = col(tr, hi, PNEU_COL_TIME) - col(tr, lo, PNEU_COL_TIME);
  if (!(dt > 0)) return 0.0;
  return (col(tr, hi, PNEU_COL_V) - col(tr, lo, PNEU_COL_V)) / dt;
}

static void absent(pneu_stage_report *s) {
  s->present = 0;
  s->t_start = s->t_end = s->v_mean = s->v_max = s->v_min = NAN;
  s->p1_end = s->p2_end = s->x_end = NAN;
}

/* Fill the statistics of a present stage over [ts, te]. */
static void stage_stats(const pneu_trace *tr, double ts, double te, pneu_stage_report *s) {
  s->present = 1;
  s->t_start = ts;
  s->t_end = te;
  pneu_trace_window(tr, PNEU_COL_V, ts, te, &s->v_mean, &s->v_min, &s->v_max);
  s->p1_end = pneu_trace_value_at(tr, PNEU_COL_P1, te);
  s->p2_end = pneu_trace_value_at(tr, PNEU_COL_P2, te);
  s->x_end = pneu_trace_value_at(tr, PNEU_COL_X, te);
}

/*
 * End of a speed transient inside [w0, w1]: sign +1 acceleration, -1 deceleration. Returns 1
 * and *t_settled if the speed settles inside the window, else 0.
 */
static int settle(const pneu_trace *tr, const pneu_report_options *o, double w0, double w1,
                  int sign, double *t_settled) {
  size_t first = pneu_trace_row_at(tr, w0);
  if (col(tr, first, PNEU_COL_TIME) < w0) ++first;
  /* Rows [first, end) lie in [w0, w1): the row at w1 is recorded after the next command (B or D)
   * and already shows its acceleration. */
  size_t end = first;
  while (end < tr->rows && col(tr, end, PNEU_COL_TIME) < w1) ++end;
  if (end <= first) return 0;

  size_t pk = first;
  double best = -INFINITY;
  for (size_t i = first; i < end; ++i) {
    double a = sign * accel(tr, i);
    if (a > best) {
      best = a;
      pk = i;
    }
  }
  if (!(best > o->a_settle)) {
    /* no transient worth the name: settled from the start */
    *t_settled = w0;
    return 1;
  }
  /* Scan forward from the steepest row, remembering the latest row that breaks |a| <= a_settle:
   * row j qualifies when the next violation after it is beyond t_j + t_settle. Going backwards
   * gives each row its next violation in O(1). */
  size_t n = end - pk;
  size_t *next_bad = malloc(n * sizeof *next_bad);
  int found = 0;
  if (next_bad) {
    size_t nb = (size_t)-1;
    for (size_t k = n; k-- > 0;) {
      if (fabs(accel(tr, pk + k)) > o->a_settle) nb = pk + k;
      next_bad[k] = nb;
    }
    for (size_t k = 0; k < n && !found; ++k) {
      double tj = col(tr, pk + k, PNEU_COL_TIME);
      if (tj + o->t_settle > w1) break;
      size_t b = next_bad[k];
      if (b == (size_t)-1 || col(tr, b, PNEU_COL_TIME) > tj + o->t_settle) {
        *t_settled = tj;
        found = 1;
      }
    }
    free(next_bad);
  } else {
    /* out of memory: the same criterion, quadratically */
    for (size_t j = pk; j < end && !found; ++j) {
      double tj = col(tr, j, PNEU_COL_TIME);
      if (tj + o->t_settle > w1) break;
      int ok = 1;
      for (size_t k = j; k < end && col(tr, k, PNEU_COL_TIME) <= tj + o->t_settle; ++k)
        if (fabs(accel(tr, k)) > o->a_settle) ok = 0;
      if (ok) {
        *t_settled = tj;
        found = 1;
      }
    }
  }
  return found;
}

/* Command and stop times from the events, else from the stage column. */
static void command_times(const pneu_trace *tr, double *tB, double *tD, double *tS) {
  *tB = *tD = *tS = NAN;
  for (size_t i = 0; i < tr->nevents; ++i) {
    const pneu_event *e = &tr->events[i];
    if (e->kind == PNEU_EVENT_COMMAND && e->phase == PNEU_PHASE_SLOW && isnan(*tB)) *tB = e->t;
    if (e->kind == PNEU_EVENT_COMMAND && e->phase == PNEU_PHASE_BRAKE && isnan(*tD)) *tD = e->t;
    if (e->kind == PNEU_EVENT_STOPPED && isnan(*tS)) *tS = e->t;
  }
  if (tr->nevents > 0) return;
  for (size_t i = 0; i < tr->rows; ++i) {
    double s = col(tr, i, PNEU_COL_STAGE), t = col(tr, i, PNEU_COL_TIME);
    if (s == PNEU_PHASE_SLOW && isnan(*tB)) *tB = t;
    if (s >= PNEU_PHASE_BRAKE && isnan(*tD)) *tD = t;
    if (s >= PNEU_PHASE_STOPPED && isnan(*tS)) *tS = t;
  }
}

/* The first finite value of a, b, c (NaN if none). */
static double first_of(double a, double b, double c) {
  return isfinite(a) ? a : isfinite(b) ? b : c;
}

pneu_status pneu_report_analyse(const pneu_trace *tr, const pneu_report_options *opt,
                                pneu_report *rep, pneu_error *err) {
  pneu_report_options o;
  if (opt)
    o = *opt;
  else
    pneu_report_default_options(&o);
  if (!rep) return pneu_error_set(err, PNEU_EINVAL, "report: no report to fill");
  memset(rep, 0, sizeof *rep);
  for (int s = 0; s < PNEU_STAGE_COUNT; ++s) absent(&rep->stage[s]);
  rep->t_B = rep->t_D = rep->t_stop = rep->x_stop = rep->t_last = NAN;
  rep->options = o;
  if (!(o.a_settle > 0) || !isfinite(o.a_settle) || !(o.t_settle >= 0) || !isfinite(o.t_settle))
    return pneu_error_set(err, PNEU_EINVAL,
                          "report: settling criterion a_settle = %g m/s^2, t_settle = %g s: "
                          "a_settle must be > 0 and t_settle >= 0",
                          o.a_settle, o.t_settle);
  if (!tr || tr->rows == 0 || !tr->data)
    return pneu_error_set(err, PNEU_EINVAL, "report: the trace has no rows");
  for (size_t i = 0; i < tr->rows; ++i) {
    double t = col(tr, i, PNEU_COL_TIME);
    if (!isfinite(t) || (i > 0 && t < col(tr, i - 1, PNEU_COL_TIME)))
      return pneu_error_set(err, PNEU_EINVAL, "report: row %zu: time %g s is %s", i + 1, t,
                            isfinite(t) ? "before the previous row's" : "not finite");
  }

  double t0 = col(tr, 0, PNEU_COL_TIME), tL = col(tr, tr->rows - 1, PNEU_COL_TIME);
  double tB, tD, tS;
  command_times(tr, &tB, &tD, &tS);
  if (isfinite(tD) && isfinite(tB) && tB >= tD) tB = NAN; /* D before B: no slow-down stage */
  rep->t_B = tB;
  rep->t_D = tD;
  rep->t_last = tL;
  rep->stopped = isfinite(tS);
  rep->t_stop = tS;
  double t_end = rep->stopped ? tS : tL;
  rep->x_stop = pneu_trace_value_at(tr, PNEU_COL_X, t_end);

  /* acceleration and steady: [t0, w1] */
  double w1 = first_of(tB, tD, t_end), ts;
  if (settle(tr, &o, t0, w1, +1, &ts) && ts < w1) {
    stage_stats(tr, t0, ts, &rep->stage[PNEU_STAGE_ACCEL]);
    stage_stats(tr, ts, w1, &rep->stage[PNEU_STAGE_STEADY]);
  } else {
    stage_stats(tr, t0, w1, &rep->stage[PNEU_STAGE_ACCEL]);
  }

  /* deceleration and positioning: [t_B, w2] */
  if (isfinite(tB)) {
    double w2 = first_of(tD, t_end, NAN);
    if (settle(tr, &o, tB, w2, -1, &ts) && ts < w2) {
      stage_stats(tr, tB, ts, &rep->stage[PNEU_STAGE_DECEL]);
      stage_stats(tr, ts, w2, &rep->stage[PNEU_STAGE_POSITIONING]);
    } else {
      stage_stats(tr, tB, w2, &rep->stage[PNEU_STAGE_DECEL]);
    }
  }

  /* braking: [t_D, stop] */
  if (isfinite(tD)) stage_stats(tr, tD, t_end, &rep->stage[PNEU_STAGE_BRAKING]);

  pneu_error_clear(err);
  return PNEU_OK;
}
