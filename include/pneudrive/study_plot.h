/**
 * @file study_plot.h
 * The charts of a parameter study: the design chart of a sweep (pneu_sweep_run) and the
 * histograms of a robustness study (pneu_robust_run), and the cycle time against the valves'
 * delay (pneu_optimal_delays), drawn with PLplot like the figures of output.h (options, formats
 * and atomic writing as there). They belong to the fitting layer (src/fit/study_plot.c, which
 * draws them with the io layer's plot kit): apart from output.h, so that neither the output
 * layer's header nor the io layer knows the fitting layer's types (tests/layering.cmake).
 */
#ifndef PNEUDRIVE_STUDY_PLOT_H
#define PNEUDRIVE_STUDY_PLOT_H

#include "pneudrive/export.h"
#include "pneudrive/output.h"
#include "pneudrive/robust.h"
#include "pneudrive/status.h"
#include "pneudrive/sweep.h"

#ifdef __cplusplus
extern "C" {
#endif

/**
 * Draw the design chart of a sweep run by pneu_sweep_run: pts[0 .. pneu_sweep_size(axes,
 * naxes)) in its order (the last axis fastest), over naxes = 1 or 2 axes (3 or more:
 * PNEU_EINVAL, nothing written), with their summary sm = pneu_sweep_summarise(pts, n,
 * accuracy) (the counts, the shortest cycle and the accuracy are taken from it; a summary of
 * another number of points: PNEU_EINVAL). Axis values are shown in mm for lengths, bar for pressures,
 * else SI; the axis titles are "KEY [unit]", opt->title (e.g. naming the config file) heads
 * the chart above a line of counts (at rest, within the accuracy, not at rest, failed) and the
 * shortest cycle at rest within the accuracy.
 *   - 1 axis: the cycle time at rest t_stop [s] against the axis value (left y axis) and the
 *     positioning error [mm] (right y axis); points not at rest or failed break both curves
 *     and are grey columns marked ○ (not at rest) or × (failed); with an accuracy, the band
 *     |error| <= accuracy is shaded on the error axis; the shortest cycle is a ★.
 *   - 2 axes: a map of t_stop, the first axis on x and the second on y, one cell per point,
 *     with a colour bar; points not at rest (light grey) or failed (grey) are neutral grey;
 *     with an accuracy, points at rest outside it are hatched and the contour |error| =
 *     accuracy is drawn (points not at rest count as outside), so the feasible region shows;
 *     the shortest cycle within it is a ★.
 * sm->accuracy [m] > 0, or INFINITY for none (the ★ is then the shortest cycle at rest). The format
 * follows the extension of `path` (.png, .svg, .pdf); sizes as for pneu_plot_write. Written
 * atomically; a failure leaves no file. Not thread-safe (PLplot keeps global state).
 */
PNEU_API pneu_status pneu_plot_sweep(const pneu_sweep_point *pts, const pneu_sweep_axis *axes,
                                     int naxes, const pneu_sweep_summary *sm, const char *path,
                                     const pneu_plot_options *opt, pneu_error *err);

/**
 * Draw a robustness study (pneu_robust_run's n points over d disturbances, sm its summary):
 * (a) histogram of the cycle time at rest [s], (b) histogram of the positioning error [mm]
 * with the ±accuracy lines, (c) the error against the most influential disturbance
 * (sm->rank[0]; mm for lengths, bar for pressures), the ±accuracy band shaded, samples not at
 * rest or failed as grey marks along the bottom. Format, sizes and atomicity as for
 * pneu_plot_write; a summary of another number of samples: PNEU_EINVAL.
 */
PNEU_API pneu_status pneu_plot_robust(const pneu_sweep_point *pts, size_t n, const pneu_disturbance *dist, int d, const pneu_robust_summary *sm, const char *path, const pneu_plot_options *opt, pneu_error *err);

/**
 * The cycle time of each scheme against the on/off valves' switching delay
 * (pneu_optimal_delays' n points; multi: with the multi-switch command): one curve per scheme
 * over the delay [ms], the infeasible points left out (a gap in the curve). Format, sizes and
 * atomicity as for pneu_plot_write.
 */
PNEU_API pneu_status pneu_plot_delays(const pneu_delay_point *pts, int n, int multi,
                                      const char *path, const pneu_plot_options *opt,
                                      pneu_error *err);

/**
 * The switching function of the direct method's solution (pneu_optimal, method direct): (a)
 * σ(t) = ∂H/∂s from the costate at d->sigma_t, (b) the spool's rate there (0 where the spool
 * stands). Format, sizes and atomicity as for pneu_plot_write.
 */
PNEU_API pneu_status pneu_plot_switching(const pneu_optimal_direct *d, const char *path,
                                         const pneu_plot_options *opt, pneu_error *err);

#ifdef __cplusplus
}
#endif
#endif
