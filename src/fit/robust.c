/*
 * Robustness studies (include/pneudrive/robust.h): designs over the disturbances, the cycles
 * through the sweep's pool (pneu_sweep_run_samples), statistics and standardised regression
 * coefficients.
 */
#include "pneudrive/robust.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "pneudrive/io.h"
#include "fit/robust_internal.h"
#include "fit/sobol.h"
#include "fit/space.h"

/* ---- random numbers: splitmix64 (Steele, Lea and Flood, OOPSLA 2014), one stream per use -- */

static uint64_t splitmix64(uint64_t *state) {
  uint64_t z = (*state += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

/* A stream of its own for (seed, what, j): the designs' numbers do not depend on each other. */
static uint64_t stream(uint64_t seed, uint64_t what, uint64_t j) {
  uint64_t s = seed ^ (0xD1B54A32D192ED03ULL * (what + 1)) ^ (0x8CB92BA72F3D8DD7ULL * (j + 1));
  (void)splitmix64(&s);
  return s;
}

static double uniform01(uint64_t *state) { return (double)(splitmix64(state) >> 11) * 0x1.0p-53; }

/* ---- parsing --------------------------------------------------------------------------- */

static const char *const design_names[] = {"sobol", "lhs", "grid", "corners"};

pneu_status pneu_robust_design_of(const char *name, pneu_design *out) {
  for (int k = 0; k < 4; ++k)
    if (strcmp(name, design_names[k]) == 0) {
      *out = (pneu_design)k;
      return PNEU_OK;
    }
  return PNEU_EKEY;
}

const char *pneu_robust_design_name(pneu_design d) {
  return (unsigned)d < 4 ? design_names[d] : "?";
}

/* A value of the disturbance's parameter, in its unit or SI, as p's file reads it (level 1:
 * a mean, gauge by the file's reference; 0: a sigma, a spread). */
static pneu_status value_of(const pneu_params *p, const char *key, const char *what,
                            const char *text, const pneu_param_info *in, int level, double *v,
                            pneu_error *err) {
  pneu_error e2;
  if (pneu_space_value(p, in, text, level, v, &e2) || !isfinite(*v))
    return pneu_error_set(err, PNEU_EUNIT, "%s: %s: %s", key, what,
                          isfinite(*v) ? e2.message : "not a finite number");
  return PNEU_OK;
}

pneu_status pneu_robust_parse_disturbance(const char *text, pneu_disturbance *out,
                                          pneu_error *err) {
  return pneu_robust_parse_disturbance_in(NULL, text, out, err);
}

pneu_status pneu_robust_parse_disturbance_in(const pneu_params *p, const char *text,
                                             pneu_disturbance *out, pneu_error *err) {
  char buf[320];
  memset(out, 0, sizeof *out);
  if (strlen(text) >= sizeof buf)
    return pneu_error_set(err, PNEU_EINVAL, "%.40s...: too long", text);
  strcpy(buf, text);
  /* KEY:LO:HI, then the distribution after the third colon */
  char *c = buf;
  for (int k = 0; k < 3 && c; ++k) c = strchr(k ? c + 1 : c, ':');
  char *dist = NULL;
  if (c) {
    *c = '\0';
    dist = c + 1;
  }
  pneu_status st = pneu_fit_parse_free_in(p, buf, &out->range, err);
  if (st) return st;
  out->dist = PNEU_DIST_UNIFORM;
  if (!dist || strcmp(dist, "uniform") == 0) return PNEU_OK;
  pneu_param_info info;
  (void)pneu_param_lookup(p, out->range.key, &info); /* found: parsed above */
  const pneu_param_info *in = &info;
  char *a = strchr(dist, ':'), *b = a ? strchr(a + 1, ':') : NULL;
  if (a) *a = '\0';
  if (strcmp(dist, "normal") != 0 || !a || !b || strchr(b + 1, ':'))
    return pneu_error_set(err, PNEU_EINVAL,
                          "%s: the distribution \"%s\" is not uniform or normal:MEAN:SIGMA",
                          out->range.key, text + (dist - buf));
  *b = '\0';
  out->dist = PNEU_DIST_NORMAL;
  if ((st = value_of(p, out->range.key, "normal mean", a + 1, in, 1, &out->mean, err)) ||
      (st = value_of(p, out->range.key, "normal sigma", b + 1, in, 0, &out->sigma, err)))
    return st;
  if (!(out->sigma > 0))
    return pneu_error_set(err, PNEU_ERANGE, "%s: normal sigma %g %s must be > 0",
                          out->range.key, out->sigma, in->unit);
  return PNEU_OK;
}

/* ---- designs --------------------------------------------------------------------------- */

size_t pneu_robust_count(pneu_design design, int d, size_t n) {
  if (d < 1 || d > PNEU_FIT_MAX_FREE) return 0;
  switch (design) {
    case PNEU_DESIGN_CORNERS: return (size_t)1 << d;
    case PNEU_DESIGN_GRID: {
      if (n < 1) return 0;
      size_t k = (size_t)floor(pow((double)n, 1.0 / d) + 1e-9);
      if (k < 2) k = 2;
      size_t total = 1;
      for (int j = 0; j < d; ++j) {
        if (total > (size_t)PNEU_ROBUST_HARD_MAX * 4 / k) return (size_t)PNEU_ROBUST_HARD_MAX * 4;
        total *= k;
      }
      return total;
    }
    case PNEU_DESIGN_SOBOL:
    case PNEU_DESIGN_LHS: return n;
    default: return 0;
  }
}

/* The standard normal distribution function. */
static double phi(double z) { return 0.5 * erfc(-z / sqrt(2.0)); }

/* The truncated normal's quantile at q in [0, 1], standardised: z in [za, zb] with
 * Φ(z) = Φ(za) + q (Φ(zb) - Φ(za)), by bisection (monotone, 80 halvings reach the double
 * resolution of any interval here). */
static double truncated_normal(double q, double za, double zb, double pa, double pb) {
  const double target = pa + q * (pb - pa);
  double lo = za, hi = zb;
  for (int it = 0; it < 80 && hi - lo > 0; ++it) {
    const double mid = 0.5 * (lo + hi);
    if (mid <= lo || mid >= hi) break;
    if (phi(mid) < target)
      lo = mid;
    else
      hi = mid;
  }
  return 0.5 * (lo + hi);
}

/* Design coordinate q in [0, 1] of disturbance ds mapped to its normalised value u. */
static double map_dist(const pneu_disturbance *ds, double q) {
  if (ds->dist != PNEU_DIST_NORMAL) return q;
  const double lo = ds->range.lo, hi = ds->range.hi;
  if (q <= 0) return 0.0;
  if (q >= 1) return 1.0;
  const double za = (lo - ds->mean) / ds->sigma, zb = (hi - ds->mean) / ds->sigma;
  const double z = truncated_normal(q, za, zb, phi(za), phi(zb));
  const double u = (ds->mean + ds->sigma * z - lo) / (hi - lo);
  return fmin(1.0, fmax(0.0, u));
}

static pneu_status check_disturbances(const pneu_disturbance *dist, int d, pneu_error *err) {
  if (d < 1 || d > PNEU_FIT_MAX_FREE)
    return pneu_error_set(err, PNEU_EINVAL, "a study needs 1 to %d disturbances, not %d",
                          PNEU_FIT_MAX_FREE, d);
  for (int j = 0; j < d; ++j) {
    const pneu_disturbance *ds = &dist[j];
    if (ds->dist == PNEU_DIST_UNIFORM) continue;
    if (ds->dist != PNEU_DIST_NORMAL || !(ds->sigma > 0) || !isfinite(ds->sigma) ||
        !isfinite(ds->mean))
      return pneu_error_set(err, PNEU_ERANGE, "%s: normal sigma %g must be > 0 and the mean "
                            "finite", ds->range.key, ds->sigma);
    const double za = (ds->range.lo - ds->mean) / ds->sigma;
    const double zb = (ds->range.hi - ds->mean) / ds->sigma;
    if (!(phi(zb) - phi(za) > 1e-12))
      return pneu_error_set(err, PNEU_ERANGE, "%s: the normal (mean %g, sigma %g) puts no "
                            "probability on [%g, %g]", ds->range.key, ds->mean, ds->sigma,
                            ds->range.lo, ds->range.hi);
  }
  return PNEU_OK;
}

/* Checks of a design of n requested samples; *count its samples. */
static pneu_status design_count(const pneu_disturbance *dist, int d, pneu_design design,
                                size_t n, size_t *count, pneu_error *err) {
  pneu_status st = check_disturbances(dist, d, err);
  if (st) return st;
  *count = pneu_robust_count(design, d, n);
  if (*count == 0) return pneu_error_set(err, PNEU_ERANGE, "a study needs at least 1 sample");
  if (*count > PNEU_ROBUST_HARD_MAX)
    return pneu_error_set(err, PNEU_ELIMIT, "%zu samples; at most %d", *count,
                          PNEU_ROBUST_HARD_MAX);
  return PNEU_OK;
}

/* Samples [first, first + m) of the designs whose points are each a function of their index
 * (sobol, grid, corners) into u[(i - first) * d + j]. */
static pneu_status design_by_index(const pneu_disturbance *dist, int d, pneu_design design,
                                   size_t n, uint64_t seed, size_t first, size_t m, double *u,
                                   pneu_error *err) {
  switch (design) {
    case PNEU_DESIGN_SOBOL: {
      pneu_sobol sob;
      if (pneu_sobol_init(&sob, d))
        return pneu_error_set(err, PNEU_ELIMIT, "sobol: at most %d dimensions",
                              PNEU_SOBOL_MAX_DIM);
      uint32_t shift[PNEU_SOBOL_MAX_DIM];
      for (int j = 0; j < d; ++j) {
        uint64_t s = stream(seed, 1, (uint64_t)j);
        shift[j] = (uint32_t)(splitmix64(&s) >> 32);
      }
      for (size_t i = first; i < first + m; ++i) {
        double q[PNEU_SOBOL_MAX_DIM];
        pneu_sobol_point(&sob, (uint32_t)i, shift, q);
        /* the centre of the point's 2^-32 cell: strictly inside (0, 1) */
        for (int j = 0; j < d; ++j)
          u[(i - first) * (size_t)d + j] = map_dist(&dist[j], q[j] + 0x1.0p-33);
      }
      return PNEU_OK;
    }
    case PNEU_DESIGN_GRID: {
      size_t k = (size_t)floor(pow((double)n, 1.0 / d) + 1e-9);
      if (k < 2) k = 2;
      for (size_t i = first; i < first + m; ++i) {
        size_t r = i;
        for (int j = d - 1; j >= 0; --j) {
          u[(i - first) * (size_t)d + j] = map_dist(&dist[j], (double)(r % k) / (double)(k - 1));
          r /= k;
        }
      }
      return PNEU_OK;
    }
    case PNEU_DESIGN_CORNERS:
      for (size_t i = first; i < first + m; ++i)
        for (int j = 0; j < d; ++j)
          u[(i - first) * (size_t)d + j] = (double)((i >> (d - 1 - j)) & 1u);
      return PNEU_OK;
    default: return pneu_error_set(err, PNEU_EINVAL, "unknown design %d", (int)design);
  }
}

pneu_status pneu_robust_design_range(const pneu_disturbance *dist, int d, pneu_design design,
                                     size_t n, uint64_t seed, size_t first, size_t count,
                                     double *u, pneu_error *err) {
  size_t all;
  pneu_status st = design_count(dist, d, design, n, &all, err);
  if (st) return st;
  if (design == PNEU_DESIGN_LHS)
    return pneu_error_set(err, PNEU_EINVAL, "lhs: a sample's strata depend on the whole design");
  if (first > all || count > all - first)
    return pneu_error_set(err, PNEU_ERANGE, "samples %zu .. %zu of %zu", first, first + count, all);
  return design_by_index(dist, d, design, n, seed, first, count, u, err);
}

pneu_status pneu_robust_design_points(const pneu_disturbance *dist, int d, pneu_design design,
                                      size_t n, uint64_t seed, double *u, pneu_error *err) {
  size_t count;
  pneu_status st = design_count(dist, d, design, n, &count, err);
  if (st) return st;
  if (design != PNEU_DESIGN_LHS) return design_by_index(dist, d, design, n, seed, 0, count, u, err);
  size_t *perm = malloc(count * sizeof *perm);
  if (!perm) return pneu_error_set(err, PNEU_ENOMEM, "out of memory for %zu samples", count);
  for (int j = 0; j < d; ++j) {
    uint64_t s = stream(seed, 2, (uint64_t)j);
    for (size_t i = 0; i < count; ++i) perm[i] = i;
    for (size_t i = count; i > 1; --i) { /* Fisher-Yates */
      const size_t k = (size_t)(uniform01(&s) * (double)i);
      const size_t t = perm[i - 1];
      perm[i - 1] = perm[k < i ? k : i - 1];
      perm[k < i ? k : i - 1] = t;
    }
    for (size_t i = 0; i < count; ++i)
      u[i * (size_t)d + j] = map_dist(&dist[j], ((double)perm[i] + uniform01(&s)) / (double)count);
  }
  free(perm);
  return PNEU_OK;
}

/* ---- the study ------------------------------------------------------------------------- */

pneu_robust_options pneu_robust_default_options(void) {
  return (pneu_robust_options){.design = PNEU_DESIGN_SOBOL, .samples = 256, .seed = 1,
                               .force = 0, .run = pneu_sweep_default_options()};
}

pneu_status pneu_robust_run(const pneu_params *base, const pneu_disturbance *dist, int d,
                            const pneu_robust_options *opt, pneu_sweep_point *pts, size_t count,
                            pneu_error *err) {
  const pneu_robust_options o = opt ? *opt : pneu_robust_default_options();
  pneu_status st = check_disturbances(dist, d, err);
  if (st) return st;
  const size_t n = pneu_robust_count(o.design, d, o.samples);
  if (n != count)
    return pneu_error_set(err, PNEU_EINVAL, "the %s design gives %zu samples, not %zu",
                          pneu_robust_design_name(o.design), n, count);
  if (n > PNEU_ROBUST_MAX_SAMPLES && !o.force)
    return pneu_error_set(err, PNEU_ELIMIT, "%zu samples; more than %d need --force", n,
                          PNEU_ROBUST_MAX_SAMPLES);
  if (n > PNEU_ROBUST_HARD_MAX)
    return pneu_error_set(err, PNEU_ELIMIT, "%zu samples; at most %d", n, PNEU_ROBUST_HARD_MAX);
  pneu_fit_free fr[PNEU_FIT_MAX_FREE];
  for (int j = 0; j < d; ++j) fr[j] = dist[j].range;
  double *u = malloc(n * (size_t)d * sizeof *u);
  if (!u) return pneu_error_set(err, PNEU_ENOMEM, "out of memory for %zu samples", n);
  st = pneu_robust_design_points(dist, d, o.design, o.samples, o.seed, u, err);
  if (!st) st = pneu_sweep_run_samples(base, fr, d, u, n, 1, &o.run, pts, err);
  free(u);
  return st;
}

/* ---- statistics ------------------------------------------------------------------------ */

static int cmp_double(const void *a, const void *b) {
  const double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

double pneu_robust_quantile(const double *sorted, size_t n, double p) {
  if (n == 0) return NAN;
  if (n == 1 || p <= 0) return sorted[0];
  if (p >= 1) return sorted[n - 1];
  const double h = p * (double)(n - 1);
  const size_t k = (size_t)floor(h);
  if (k + 1 >= n) return sorted[n - 1];
  return sorted[k] + (h - (double)k) * (sorted[k + 1] - sorted[k]);
}

pneu_status pneu_robust_stats_of(const double *y, size_t n, double *scratch, pneu_robust_stats *s) {
  *s = (pneu_robust_stats){.n = n, .mean = NAN, .sigma = NAN, .p5 = NAN, .p50 = NAN,
                           .p95 = NAN, .min = NAN, .max = NAN};
  if (n == 0) return PNEU_OK;
  double *w = scratch ? scratch : malloc(n * sizeof *w);
  if (!w) return PNEU_ENOMEM;
  /* two passes (mean, then squared deviations): no cancellation for values far from 0 */
  double sum = 0;
  for (size_t i = 0; i < n; ++i) sum += y[i];
  const double mean = sum / (double)n;
  double ss = 0;
  for (size_t i = 0; i < n; ++i) ss += (y[i] - mean) * (y[i] - mean);
  s->mean = mean;
  s->sigma = n > 1 ? sqrt(ss / (double)(n - 1)) : 0.0;
  memcpy(w, y, n * sizeof *w);
  qsort(w, n, sizeof *w, cmp_double);
  s->min = w[0];
  s->max = w[n - 1];
  s->p5 = pneu_robust_quantile(w, n, 0.05);
  s->p50 = pneu_robust_quantile(w, n, 0.50);
  s->p95 = pneu_robust_quantile(w, n, 0.95);
  if (!scratch) free(w);
  return PNEU_OK;
}

/* Solve the m × m system A z = b in place (Gaussian elimination, partial pivoting); 1 if
 * singular. */
static int solve_dense(double *A, double *b, int m) {
  for (int c = 0; c < m; ++c) {
    int piv = c;
    for (int r = c + 1; r < m; ++r)
      if (fabs(A[r * m + c]) > fabs(A[piv * m + c])) piv = r;
    if (!(fabs(A[piv * m + c]) > 1e-300)) return 1;
    if (piv != c) {
      for (int k = 0; k < m; ++k) {
        const double t = A[c * m + k];
        A[c * m + k] = A[piv * m + k];
        A[piv * m + k] = t;
      }
      const double t = b[c];
      b[c] = b[piv];
      b[piv] = t;
    }
    for (int r = c + 1; r < m; ++r) {
      const double f = A[r * m + c] / A[c * m + c];
      for (int k = c; k < m; ++k) A[r * m + k] -= f * A[c * m + k];
      b[r] -= f * b[c];
    }
  }
  for (int c = m - 1; c >= 0; --c) {
    double v = b[c];
    for (int k = c + 1; k < m; ++k) v -= A[c * m + k] * b[k];
    b[c] = v / A[c * m + c];
  }
  return 0;
}

pneu_status pneu_robust_src_cm(const double *cm, int stride, int d, int y, size_t n, double *src,
                               double *r2, pneu_error *err) {
  if (d < 1 || d > PNEU_FIT_MAX_FREE || n < (size_t)d + 2)
    return pneu_error_set(err, PNEU_EINVAL, "SRC of %d inputs needs more than %d samples, got %zu",
                          d, d + 1, n);
  for (int j = 0; j < d; ++j) src[j] = 0.0;
  *r2 = 1.0;
  const double syy = cm[y * stride + y];
  if (!(syy > 0)) return PNEU_OK; /* a constant response: nothing moves it */
  /* the normal equations of the standardised fit are the correlation matrix, well
   * conditioned whatever the units */
  double A[PNEU_FIT_MAX_FREE * PNEU_FIT_MAX_FREE] = {0}, b[PNEU_FIT_MAX_FREE] = {0};
  int idx[PNEU_FIT_MAX_FREE], m = 0; /* inputs that vary */
  for (int j = 0; j < d; ++j)
    if (cm[j * stride + j] > 0) idx[m++] = j;
  for (int a = 0; a < m; ++a) {
    const double sa = sqrt(cm[idx[a] * stride + idx[a]]);
    b[a] = cm[idx[a] * stride + y] / (sa * sqrt(syy));
    for (int c = 0; c < m; ++c)
      A[a * m + c] = cm[idx[a] * stride + idx[c]] / (sa * sqrt(cm[idx[c] * stride + idx[c]]));
  }
  double rhs[PNEU_FIT_MAX_FREE];
  memcpy(rhs, b, sizeof rhs);
  if (m > 0 && solve_dense(A, rhs, m))
    return pneu_error_set(err, PNEU_ECONSIST, "SRC: the inputs are linearly dependent");
  double explained = 0; /* r2 = b^T beta for the standardised fit */
  for (int a = 0; a < m; ++a) {
    src[idx[a]] = rhs[a];
    explained += rhs[a] * b[a];
  }
  *r2 = explained;
  return PNEU_OK;
}

pneu_status pneu_robust_src(const double *x, const double *y, size_t n, int d, double *src,
                            double *r2, pneu_error *err) {
  if (d < 1 || d > PNEU_FIT_MAX_FREE || n < (size_t)d + 2)
    return pneu_error_set(err, PNEU_EINVAL, "SRC of %d inputs needs more than %d samples, got %zu",
                          d, d + 1, n);
  /* two passes: the means, then the co-moments about them (column d is y) */
  enum { S = PNEU_FIT_MAX_FREE + 1 };
  double mean[S] = {0}, cm[S * S] = {0};
  for (size_t i = 0; i < n; ++i) {
    mean[d] += y[i];
    for (int j = 0; j < d; ++j) mean[j] += x[i * (size_t)d + j];
  }
  for (int j = 0; j <= d; ++j) mean[j] /= (double)n;
  for (size_t i = 0; i < n; ++i) {
    double z[S];
    for (int j = 0; j < d; ++j) z[j] = x[i * (size_t)d + j] - mean[j];
    z[d] = y[i] - mean[d];
    for (int a = 0; a <= d; ++a)
      for (int c = 0; c <= d; ++c) cm[a * S + c] += z[a] * z[c];
  }
  return pneu_robust_src_cm(cm, S, d, d, n, src, r2, err);
}

pneu_status pneu_robust_summarise(const pneu_sweep_point *pts, size_t n, int d, double accuracy,
                                  pneu_robust_summary *s, pneu_error *err) {
  pneu_robust_acc *a = malloc(sizeof *a);
  if (!a) return pneu_error_set(err, PNEU_ENOMEM, "out of memory for a summary");
  pneu_status st = pneu_robust_acc_init(a, d, accuracy, err);
  if (st) {
    memset(s, 0, sizeof *s);
    free(a);
    return st;
  }
  for (size_t i = 0; i < n; ++i) pneu_robust_acc_add(a, &pts[i], i);
  st = pneu_robust_acc_summary(a, s, err);
  free(a);
  return st;
}
