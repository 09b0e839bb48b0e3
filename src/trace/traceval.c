/* A trace column as a piecewise linear function of time (declared in pneudrive/trace.h). */
#include "pneudrive/trace.h"

#include <math.h>

static double at(const pneu_trace *tr, size_t i, int c) { return pneu_trace_row(tr, i)[c]; }

size_t pneu_trace_row_at(const pneu_trace *tr, double t) {
  size_t lo = 0, hi = tr->rows; /* invariant: rows [0, lo) have time <= t, [hi, n) > t */
  while (lo < hi) {
    size_t mid = lo + (hi - lo) / 2;
    if (at(tr, mid, PNEU_COL_TIME) <= t)
      lo = mid + 1;
    else
      hi = mid;
  }
  return lo > 0 ? lo - 1 : 0;
}

double pneu_trace_value_at(const pneu_trace *tr, int c, double t) {
  if (tr->rows == 0) return NAN;
  size_t i = pneu_trace_row_at(tr, t);
  double t0 = at(tr, i, PNEU_COL_TIME), y0 = at(tr, i, c);
  if (i + 1 >= tr->rows || t <= t0) return y0;
  double t1 = at(tr, i + 1, PNEU_COL_TIME), y1 = at(tr, i + 1, c);
  if (!(t1 > t0)) return y1;
  return y0 + (y1 - y0) * (t - t0) / (t1 - t0);
}

void pneu_trace_window(const pneu_trace *tr, int c, double ts, double te, double *mean,
                       double *min, double *max) {
  double y0 = pneu_trace_value_at(tr, c, ts), y1 = pneu_trace_value_at(tr, c, te);
  double ymax = fmax(y0, y1), ymin = fmin(y0, y1), integral = 0.0, tp = ts, yp = y0;
  for (size_t i = pneu_trace_row_at(tr, ts); i < tr->rows; ++i) {
    double t = at(tr, i, PNEU_COL_TIME);
    if (t <= ts) continue;
    if (t >= te) break;
    double y = at(tr, i, c);
    if (y > ymax) ymax = y;
    if (y < ymin) ymin = y;
    integral += 0.5 * (y + yp) * (t - tp);
    tp = t;
    yp = y;
  }
  integral += 0.5 * (y1 + yp) * (te - tp);
  *mean = te > ts ? integral / (te - ts) : y0;
  if (min) *min = ymin;
  if (max) *max = ymax;
}
