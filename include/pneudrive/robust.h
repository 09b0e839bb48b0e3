/**
 * @file robust.h
 * Robustness studies: the positioning cycle over a set of disturbed drives (load mass, supply
 * pressure, friction, external force varying over their ranges), its statistics, and which
 * disturbance moves the result most.
 *
 * A study draws n samples of d disturbances (each a real parameter with a range [lo, hi] and a
 * distribution: uniform on the range, or normal with mean and σ truncated to the range) by one
 * of four designs, runs one cycle per sample on the sweep's threads (pneu_sweep_run_samples:
 * the same pool and the same [0, 1]^d parameter space as fit, tune and sweep), and summarises:
 * the cycle time at rest and the final error (mean, σ, p5, p50, p95, worst), the fraction of
 * samples at rest within ±DL, the worst samples, and a sensitivity ranking by standardised
 * regression coefficients (SRC) of a linear least-squares fit over the samples.
 *
 * Designs (u in [0, 1]^d, then mapped through each disturbance's distribution):
 *  - sobol: the Sobol' sequence (Gray-code order) with the direction numbers of Joe and Kuo,
 *    "Constructing Sobol sequences with better two-dimensional projections", SIAM J. Sci.
 *    Comput. 30 (2008) 2635-2654, table new-joe-kuo-6.21201 (its first 16 dimensions are
 *    data in src/fit/sobol.c), digitally shifted by a seeded random word per dimension (a
 *    shift keeps every stratification property of the net);
 *  - lhs: Latin hypercube, one sample in each of the n strata of every dimension, strata
 *    permuted and jittered by the seed;
 *  - grid: k = floor(n^(1/d)) evenly spaced values from lo to hi per dimension (k >= 2), k^d
 *    samples, the last disturbance fastest;
 *  - corners: the 2^d corners of the box (n is ignored).
 * Every random number comes from a splitmix64 stream of the seed: the same seed gives the
 * same samples, and each sample's cycle does not depend on which thread or process ran it,
 * so the results are the same for any number of threads (and MPI ranks, see cli/mpi.c).
 */
#ifndef PNEUDRIVE_ROBUST_H
#define PNEUDRIVE_ROBUST_H

#include <stddef.h>
#include <stdint.h>

#include "pneudrive/export.h"
#include "pneudrive/fit.h"
#include "pneudrive/sweep.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Most samples of a study unless forced (--force). */
#define PNEU_ROBUST_MAX_SAMPLES 100000
/** Most samples of a study even when forced (a study streams its samples: memory does not grow
 * with them, but the lhs design holds 8 bytes per sample and disturbance; an MPI gather 0.6 kB). */
#define PNEU_ROBUST_HARD_MAX 4000000
/** Worst samples listed by a summary. */
#define PNEU_ROBUST_WORST 5

/** Distribution of a disturbance over its range. */
typedef enum pneu_dist { PNEU_DIST_UNIFORM = 0, PNEU_DIST_NORMAL = 1 } pneu_dist;

/** A disturbance: a real parameter, its range (SI), its distribution. */
typedef struct pneu_disturbance {
  pneu_fit_free range; /**< key, lo < hi */
  pneu_dist dist;
  double mean, sigma; /**< normal: SI, sigma > 0; the normal is truncated to [lo, hi] */
} pneu_disturbance;

/** Sampling designs. */
typedef enum pneu_design {
  PNEU_DESIGN_SOBOL = 0,
  PNEU_DESIGN_LHS = 1,
  PNEU_DESIGN_GRID = 2,
  PNEU_DESIGN_CORNERS = 3
} pneu_design;

/** Parse "KEY:LO:HI", "KEY:LO:HI:uniform" or "KEY:LO:HI:normal:MEAN:SIGMA" (values may carry
 * units: "carriage.mass:4kg:9kg:normal:6.5kg:1kg"). */
PNEU_API pneu_status pneu_robust_parse_disturbance(const char *text, pneu_disturbance *out, pneu_error *err);
/** pneu_robust_parse_disturbance for the drive p describes: KEY may be an instance's own,
 * netlist.NAME.KEY (pneu_param_lookup). p NULL: the table only. */
PNEU_API pneu_status pneu_robust_parse_disturbance_in(const pneu_params *p, const char *text,
                                                      pneu_disturbance *out, pneu_error *err);

/** Design by name ("sobol", "lhs", "grid", "corners"); PNEU_EKEY if unknown. */
PNEU_API pneu_status pneu_robust_design_of(const char *name, pneu_design *out);
/** Name of a design. */
PNEU_API const char *pneu_robust_design_name(pneu_design d);

/** Number of samples a design gives for n requested over d disturbances (grid: k^d, corners:
 * 2^d, else n); 0 if d is out of 1 .. PNEU_FIT_MAX_FREE or n < 1. */
PNEU_API size_t pneu_robust_count(pneu_design design, int d, size_t n);

/**
 * The normalised samples u[i * d + j] in [0, 1] of count = pneu_robust_count(design, d, n)
 * samples: the design's point mapped through disturbance j's distribution (uniform: itself;
 * truncated normal: the inverse of its distribution function) and expressed between lo and
 * hi. u holds count * d values.
 */
PNEU_API pneu_status pneu_robust_design_points(const pneu_disturbance *dist, int d, pneu_design design, size_t n, uint64_t seed, double *u, pneu_error *err);

/** How to run a study. */
typedef struct pneu_robust_options {
  pneu_design design;
  size_t samples;    /**< requested samples (see pneu_robust_count) */
  uint64_t seed;
  int force;         /**< allow more than PNEU_ROBUST_MAX_SAMPLES (up to the hard maximum) */
  pneu_sweep_options run; /**< threads, the share of the samples to run, progress */
} pneu_robust_options;

/** Defaults: Sobol, 256 samples, seed 1, one thread per processor. */
PNEU_API pneu_robust_options pneu_robust_default_options(void);

/**
 * Run a study: the design's samples (u as from pneu_robust_design_points) as cycles of base
 * with each disturbance set, into pts[0 .. count) (count = pneu_robust_count(...), the caller
 * allocates it; opt->run.first/count: only that share runs). A sample that fails is reported
 * in its point. Fails as a whole for bad disturbances (unknown or repeated keys, bounds, σ),
 * too many samples, or an invalid base.
 */
PNEU_API pneu_status pneu_robust_run(const pneu_params *base, const pneu_disturbance *dist, int d, const pneu_robust_options *opt, pneu_sweep_point *pts, size_t count, pneu_error *err);

/** Statistics of n values: mean, σ (sample, n - 1), quantiles (linear interpolation between
 * order statistics, p = (k - 1)/(n - 1) at the k-th smallest: Hyndman-Fan type 7), min, max.
 * n = 0: all NaN. */
typedef struct pneu_robust_stats {
  size_t n;
  double mean, sigma, p5, p50, p95, min, max;
} pneu_robust_stats;

/** Statistics of y[0 .. n) (scratch: n doubles of work space, or NULL to allocate). */
PNEU_API pneu_status pneu_robust_stats_of(const double *y, size_t n, double *scratch, pneu_robust_stats *s);

/** Quantile p in [0, 1] of sorted[0 .. n) (type 7, as above). */
PNEU_API double pneu_robust_quantile(const double *sorted, size_t n, double p);

/**
 * Standardised regression coefficients: the least-squares fit y = b0 + Σ b_j x_j over n
 * samples (x row-major, n × d), src_j = b_j σ(x_j) / σ(y), and its coefficient of
 * determination r2 (for a linear response src_j² sum to r2 = 1; a small r2 says the linear
 * ranking is a poor summary). σ(y) = 0: every src_j = 0 and r2 = 1. Needs n > d + 1.
 */
PNEU_API pneu_status pneu_robust_src(const double *x, const double *y, size_t n, int d, double *src, double *r2, pneu_error *err);

/** What a study's samples add up to. */
typedef struct pneu_robust_summary {
  size_t n;                       /**< samples */
  size_t at_rest, moving, failed; /**< as for a sweep */
  size_t open;                    /**< at rest with the supply still open (valves not final:
                                       never within) */
  size_t within;                  /**< positioned: at rest, valves final, |error| <= accuracy
                                       over the dwell (pneu_result_within) */
  double accuracy;                /**< [m] */
  double fraction_within;         /**< within / n */
  pneu_robust_stats t_stop;       /**< [s] over the samples at rest */
  pneu_robust_stats error;        /**< [m] over the samples at rest */
  double error_worst;             /**< [m] the error of largest magnitude (signed) */
  double src_error[PNEU_FIT_MAX_FREE], src_t[PNEU_FIT_MAX_FREE]; /**< SRC over the samples at
                                       rest (NaN if fewer than d + 2) */
  double r2_error, r2_t;
  int rank[PNEU_FIT_MAX_FREE];    /**< disturbances by |src_error|, largest first */
  size_t worst[PNEU_ROBUST_WORST]; /**< the worst samples: failed and not at rest first, then
                                       by |error| */
  int nworst;
} pneu_robust_summary;

/** Summarise the n points of a study over d disturbances; accuracy [m] > 0. */
PNEU_API pneu_status pneu_robust_summarise(const pneu_sweep_point *pts, size_t n, int d, double accuracy, pneu_robust_summary *s, pneu_error *err);

/* ---- the summary of a stream of samples (bounded memory) ---------------------------------- */

/** Values kept exactly per statistic: up to this many samples at rest, the quantiles are the
 * exact ones (type 7); beyond, P-square estimates (below). */
#define PNEU_ROBUST_EXACT 4096

/**
 * One value's statistics over a stream, in memory independent of the stream's length: count,
 * mean and σ by Welford's update, min and max, and p5, p50, p95. While at most
 * PNEU_ROBUST_EXACT values have come they are kept and the quantiles are exact; from the next
 * one on, each quantile is the P-square estimate of R. Jain and I. Chlamtac, "The P² algorithm
 * for dynamic calculation of quantiles and histograms without storing observations", Commun.
 * ACM 28 (1985) 1076-1085: five markers per quantile, started here at the exact order
 * statistics of the values kept. Its error for smooth distributions is a small fraction of the
 * spread: over 10^5 uniform, normal and exponential values 0.05 % of p95 - p5 at most (p5,
 * p50, p95; tests/test_robust.c holds it to 0.5 %); mean, σ, min and max stay exact.
 */
typedef struct pneu_robust_stream_stats {
  size_t n;
  double mean, m2, min, max;
  double kept[PNEU_ROBUST_EXACT]; /* the first values (exact quantiles) */
  double q[3][5], pos[3][5], want[3][5]; /* P-square markers: heights, positions, desired */
} pneu_robust_stream_stats;

/** Start: no values. */
PNEU_API void pneu_robust_stream_init(pneu_robust_stream_stats *s);
/** One more value (finite). */
PNEU_API void pneu_robust_stream_add(pneu_robust_stream_stats *s, double v);
/** The statistics so far (n = 0: all NaN). */
PNEU_API void pneu_robust_stream_stats_of(const pneu_robust_stream_stats *s, pneu_robust_stats *out);

/**
 * A study's summary built one sample at a time (robust streams its rows to the output and
 * keeps only this): the counts, the cycle time's and the error's statistics
 * (pneu_robust_stream_stats), the sensitivities from the co-moments of the disturbances, t_stop
 * and the error (Welford's update for a covariance matrix: the same standardised regression as
 * pneu_robust_src, to rounding), and copies of the worst samples. Its size does not depend on
 * the number of samples. pneu_robust_summarise is this over an array.
 */
typedef struct pneu_robust_acc {
  int d;
  double accuracy;
  size_t n, at_rest, moving, failed, within, open;
  double error_worst;
  pneu_robust_stream_stats t, e;
  double mean[PNEU_FIT_MAX_FREE + 2];  /* of x_1..x_d, t_stop, error over the samples at rest */
  double cm[(PNEU_FIT_MAX_FREE + 2) * (PNEU_FIT_MAX_FREE + 2)]; /* co-moment sums */
  pneu_sweep_point worst[PNEU_ROBUST_WORST];
  size_t worst_index[PNEU_ROBUST_WORST];
  int nworst;
} pneu_robust_acc;

/** Start a summary of samples over d disturbances; accuracy [m] > 0. */
PNEU_API pneu_status pneu_robust_acc_init(pneu_robust_acc *a, int d, double accuracy, pneu_error *err);
/** Add sample number index (its place in the study, for the worst list). */
PNEU_API void pneu_robust_acc_add(pneu_robust_acc *a, const pneu_sweep_point *p, size_t index);
/** The summary of the samples added (s->worst: their indices). */
PNEU_API pneu_status pneu_robust_acc_summary(const pneu_robust_acc *a, pneu_robust_summary *s, pneu_error *err);
/** The k-th worst sample's copy (k < s->nworst), as s->worst[k] numbers it. */
PNEU_API const pneu_sweep_point *pneu_robust_acc_worst(const pneu_robust_acc *a, int k);

/**
 * The normalised samples first .. first + count - 1 of the design (as pneu_robust_design_points
 * gives them, u[(i - first) * d + j]), without computing the others: sobol, grid and corners
 * (a stream of samples computes its points a chunk at a time); lhs needs the whole design
 * (PNEU_EINVAL).
 */
PNEU_API pneu_status pneu_robust_design_range(const pneu_disturbance *dist, int d, pneu_design design, size_t n, uint64_t seed, size_t first, size_t count, double *u, pneu_error *err);

/* ---- robust tuning ------------------------------------------------------------------------ */

/** Robust tuning: the switching points that keep every disturbed drive accurate. */
typedef struct pneu_robust_tune_options {
  pneu_tune_options tune;        /**< accuracy, starts, evaluations */
  const pneu_disturbance *dist;  /**< the disturbances */
  int nd;
  pneu_design design;            /**< the samples every evaluation runs (default Sobol', 64:
                                      the corners alone miss the interior's worst errors) */
  size_t samples;
  uint64_t seed;
  double quantile;               /**< the objective: 1 the worst cycle time over the samples,
                                      else that quantile of it (0.95: p95) */
  int jobs;                      /**< threads per evaluation (< 1: one per processor) */
} pneu_robust_tune_options;

/** Defaults: the tune defaults, 64 Sobol' samples, seed 1, the worst case, one thread per
 * processor. */
PNEU_API pneu_robust_tune_options pneu_robust_tune_default_options(void);

/**
 * Minimise the worst (or the quantile's) cycle time over the samples of the disturbances,
 * subject to |error| <= accuracy on every sample and every sample at rest (NLopt COBYLA, as
 * pneu_tune; the same samples at every evaluation). res->t_stop0, t_stop: that objective before
 * and after, res->error0, error: the largest |error| over the samples before and after (NaN
 * where a sample failed or did not stop); feasible: the tuned points hold the accuracy on every
 * sample. before, after (may be NULL; pneu_robust_count(design, nd, samples) points each): the
 * samples' cycles with the given and the tuned points. A disturbed key that is also tuned is
 * an error.
 */
PNEU_API pneu_status pneu_tune_robust(const pneu_params *base, const pneu_fit_free *fr, int nfree, const pneu_robust_tune_options *opt, pneu_fit_progress_fn progress, void *user, pneu_tune_result *res, pneu_sweep_point *before, pneu_sweep_point *after, pneu_error *err);

#ifdef __cplusplus
}
#endif
#endif
