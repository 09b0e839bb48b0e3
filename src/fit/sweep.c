/*
 * Parameter sweeps (include/pneudrive/sweep.h). Workers take the next point from a shared
 * atomic counter, so the load balances by itself (cycles with a late stop or a failure take
 * longer). Each worker owns one simulator and re-parametrises it per point; points are written
 * only by the worker that took them, so the result does not depend on the schedule.
 */
#define _POSIX_C_SOURCE 200809L /* sysconf, pthreads */
#include "pneudrive/sweep.h"

#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "pneudrive/report.h"
#include "fit/features.h"
#include "fit/space.h"

typedef struct sweep_job {
  const pneu_params *base;
  const pneu_fit_free *fr;
  pneu_param_info info[PNEU_FIT_MAX_FREE];
  const int *n;     /* grid: values per axis; NULL when the points are given */
  const double *u;  /* given points: npoints x naxes normalised coordinates */
  int naxes;
  size_t npoints;   /* all points (the index space) */
  size_t end;       /* one past the last point this run computes */
  size_t origin;    /* the point that points[0] (and u[0]) holds: first with opt.chunk, else 0 */
  pneu_sweep_point *points;
  const char *const *features;
  int nfeatures;
  int need_trace; /* a stage feature is asked for */
  atomic_size_t next;
  pneu_sweep_progress_fn progress;
  void *progress_user;
  size_t done, total; /* points finished (under lock) of total */
  pthread_mutex_t lock;
} sweep_job;

size_t pneu_sweep_size(const pneu_sweep_axis *axes, int naxes) {
  size_t total = 1;
  for (int j = 0; j < naxes; ++j) {
    if (axes[j].n < 1 || (size_t)axes[j].n > PNEU_SWEEP_MAX_POINTS / total) return 0;
    total *= (size_t)axes[j].n;
  }
  return total;
}

/* Normalised coordinates u of point i (last axis fastest): u_j = k_j / (n_j - 1). */
static void point_coords(const sweep_job *job, size_t i, double *u) {
  if (job->u) {
    memcpy(u, job->u + (i - job->origin) * (size_t)job->naxes, (size_t)job->naxes * sizeof *u);
    return;
  }
  for (int j = job->naxes - 1; j >= 0; --j) {
    const size_t n = (size_t)job->n[j], k = i % n;
    i /= n;
    u[j] = n > 1 ? (double)k / (double)(n - 1) : 0.0;
  }
}

/* The point failed: its status and the start of the message (the place and the reason come
 * first; a solver failure's state vector is what gets cut). */
static void fail_point(pneu_sweep_point *pt, pneu_status st, const pneu_error *err) {
  pt->status = st;
  size_t len = strlen(err->message);
  if (len >= sizeof pt->message) len = sizeof pt->message - 1;
  memcpy(pt->message, err->message, len);
  pt->message[len] = '\0';
}

/* The features of a cycle that ran; tr NULL when none of them needs a trace. */
static void point_features(const sweep_job *job, pneu_sweep_point *pt, const pneu_trace *tr) {
  pneu_report rep;
  pneu_error err;
  const int have = tr && pneu_report_analyse(tr, NULL, &rep, &err) == PNEU_OK;
  for (int k = 0; k < job->nfeatures; ++k) {
    int present;
    double v;
    pneu_fit_feature_of(job->features[k], tr, have ? &rep : NULL, &pt->res, &v, &present);
    pt->feature[k] = present ? v : NAN;
  }
}

static void run_point(sweep_job *job, pneu_sim **sim, pneu_trace *tr, size_t i) {
  pneu_sweep_point *pt = &job->points[i - job->origin];
  double u[PNEU_FIT_MAX_FREE];
  pneu_params p;
  pneu_error err;
  memset(pt, 0, sizeof *pt);
  for (int k = 0; k < PNEU_SWEEP_MAX_FEATURES; ++k) pt->feature[k] = NAN;
  point_coords(job, i, u);
  pneu_space_apply(job->base, job->fr, job->info, job->naxes, u, &p);
  for (int j = 0; j < job->naxes; ++j)
    pt->value[j] = *(const double *)pneu_param_ptr(&p, &job->info[j]);
  pneu_status st = *sim ? pneu_sim_set_params(*sim, &p, &err) : pneu_sim_create(sim, &p, &err);
  if (tr) pneu_trace_clear(tr);
  if (!st) st = pneu_sim_run(*sim, tr, &pt->res, &err);
  if (st)
    fail_point(pt, st, &err);
  else
    point_features(job, pt, tr);
}

static void *worker(void *arg) {
  sweep_job *job = arg;
  pneu_sim *sim = NULL;
  pneu_trace tr;
  pneu_trace_init(&tr);
  for (;;) {
    const size_t i = atomic_fetch_add(&job->next, 1);
    if (i >= job->end) break;
    run_point(job, &sim, job->need_trace ? &tr : NULL, i);
    if (job->progress) {
      pthread_mutex_lock(&job->lock);
      job->progress(job->progress_user, ++job->done, job->total);
      pthread_mutex_unlock(&job->lock);
    }
  }
  pneu_trace_free(&tr);
  pneu_sim_destroy(sim);
  return NULL;
}

int pneu_sweep_jobs(int jobs, size_t npoints) {
  if (jobs < 1) {
    const long cpus = sysconf(_SC_NPROCESSORS_ONLN);
    jobs = cpus > 0 ? (int)(cpus < 256 ? cpus : 256) : 1;
  }
  if ((size_t)jobs > npoints) jobs = npoints > 0 ? (int)npoints : 1;
  return jobs;
}

pneu_sweep_options pneu_sweep_default_options(void) {
  return (pneu_sweep_options){.jobs = 0, .features = NULL, .nfeatures = 0, .first = 0, .count = 0,
                              .progress = NULL, .progress_user = NULL};
}

/* Check the options and the base, resolve the free parameters: what grid and given points
 * share. */
static pneu_status job_setup(sweep_job *job, const pneu_params *base, const pneu_fit_free *fr,
                             int naxes, const pneu_sweep_options *o, pneu_error *err) {
  if (naxes < 1 || naxes > PNEU_FIT_MAX_FREE)
    return pneu_error_set(err, PNEU_EINVAL, "a sweep needs 1 to %d axes, not %d",
                          PNEU_FIT_MAX_FREE, naxes);
  pneu_status st = pneu_params_validate(base, err);
  if (st) return st;
  job->base = base;
  job->naxes = naxes;
  job->features = o->features;
  job->nfeatures = o->nfeatures;
  job->progress = o->progress;
  job->progress_user = o->progress_user;
  if (o->nfeatures < 0 || o->nfeatures > PNEU_SWEEP_MAX_FEATURES || (o->nfeatures && !o->features))
    return pneu_error_set(err, PNEU_EINVAL, "a sweep evaluates 0 to %d features, not %d",
                          PNEU_SWEEP_MAX_FEATURES, o->nfeatures);
  for (int k = 0; k < o->nfeatures; ++k) {
    double v;
    int present;
    if (pneu_fit_feature_of(o->features[k], NULL, NULL, NULL, &v, &present) == PNEU_EKEY)
      return pneu_error_set(err, PNEU_EKEY, "unknown cycle feature \"%s\" (e.g. "
                            "steady.v_mean_m_s, positioning.t_end_s, final.t_stop_s)",
                            o->features[k]);
    if (strncmp(o->features[k], "final.", 6) != 0) job->need_trace = 1;
  }
  double x0[PNEU_FIT_MAX_FREE], u0[PNEU_FIT_MAX_FREE];
  job->fr = fr;
  return pneu_space_resolve(base, fr, naxes, job->info, x0, u0, err);
}

/* Run the points [o->first, o->first + o->count) of job on o->jobs threads. */
static pneu_status job_run(sweep_job *job, const pneu_sweep_options *o, pneu_error *err) {
  const size_t first = o->first < job->npoints ? o->first : job->npoints;
  size_t count = job->npoints - first;
  if (o->count && o->count < count) count = o->count;
  job->end = first + count;
  job->origin = o->chunk ? first : 0;
  job->total = count;
  job->done = 0;
  atomic_init(&job->next, first);
  if (count == 0) return PNEU_OK;
  const int jobs = pneu_sweep_jobs(o->jobs, count);
  pthread_t *tid = jobs > 1 ? malloc((size_t)(jobs - 1) * sizeof *tid) : NULL;
  if (jobs > 1 && !tid)
    return pneu_error_set(err, PNEU_ENOMEM, "out of memory for %d threads", jobs);
  if (pthread_mutex_init(&job->lock, NULL) != 0) {
    free(tid);
    return pneu_error_set(err, PNEU_ENOMEM, "cannot create the sweep's lock");
  }
  int started = 0;
  for (; started < jobs - 1; ++started)
    if (pthread_create(&tid[started], NULL, worker, job) != 0) break;
  worker(job); /* this thread works too; with no helper thread it does all the points */
  for (int t = 0; t < started; ++t) pthread_join(tid[t], NULL);
  pthread_mutex_destroy(&job->lock);
  free(tid);
  return PNEU_OK;
}

pneu_status pneu_sweep_run(const pneu_params *base, const pneu_sweep_axis *axes, int naxes,
                           const pneu_sweep_options *opt, pneu_sweep_point *points,
                           pneu_error *err) {
  const pneu_sweep_options o = opt ? *opt : pneu_sweep_default_options();
  sweep_job job = {.points = points};
  if (naxes < 1 || naxes > PNEU_FIT_MAX_FREE)
    return pneu_error_set(err, PNEU_EINVAL, "a sweep needs 1 to %d axes, not %d",
                          PNEU_FIT_MAX_FREE, naxes);
  pneu_fit_free fr[PNEU_FIT_MAX_FREE];
  int n[PNEU_FIT_MAX_FREE];
  for (int j = 0; j < naxes; ++j) {
    fr[j] = axes[j].range;
    n[j] = axes[j].n;
  }
  pneu_status st = job_setup(&job, base, fr, naxes, &o, err);
  if (st) return st;
  for (int j = 0; j < naxes; ++j)
    if (n[j] < 1)
      return pneu_error_set(err, PNEU_ERANGE, "sweep axis %s: %d values; at least 1",
                            fr[j].key, n[j]);
  job.n = n;
  job.npoints = pneu_sweep_size(axes, naxes);
  if (job.npoints == 0)
    return pneu_error_set(err, PNEU_ELIMIT, "the sweep has more than %d points",
                          PNEU_SWEEP_MAX_POINTS);
  return job_run(&job, &o, err);
}

pneu_status pneu_sweep_run_samples(const pneu_params *base, const pneu_fit_free *fr, int nfree,
                                   const double *u, size_t npoints, int allow_more,
                                   const pneu_sweep_options *opt, pneu_sweep_point *points,
                                   pneu_error *err) {
  const pneu_sweep_options o = opt ? *opt : pneu_sweep_default_options();
  sweep_job job = {.points = points, .u = u, .npoints = npoints};
  pneu_status st = job_setup(&job, base, fr, nfree, &o, err);
  if (st) return st;
  if (npoints > PNEU_SWEEP_MAX_POINTS && !allow_more)
    return pneu_error_set(err, PNEU_ELIMIT, "%zu points; more than %d", npoints,
                          PNEU_SWEEP_MAX_POINTS);
  /* the coordinates given: every point's, or a chunk's (o.chunk: u[0] is point o.first's) */
  const size_t first = o.chunk ? (o.first < npoints ? o.first : npoints) : 0;
  const size_t given = o.chunk ? (o.count && o.count < npoints - first ? o.count : npoints - first)
                               : npoints;
  for (size_t k = 0; k < given * (size_t)nfree; ++k)
    if (!(u[k] >= 0.0 && u[k] <= 1.0))
      return pneu_error_set(err, PNEU_ERANGE, "point %zu: normalised coordinate %g outside [0, 1]",
                            first + k / (size_t)nfree, u[k]);
  return job_run(&job, &o, err);
}

void pneu_sweep_tally_init(pneu_sweep_tally *t, double accuracy) {
  memset(t, 0, sizeof *t);
  t->sm = (pneu_sweep_summary){.accuracy = accuracy, .error_lo = INFINITY, .error_hi = -INFINITY};
  t->same = 1;
}

void pneu_sweep_tally_add(pneu_sweep_tally *t, const pneu_sweep_point *p, size_t index) {
  pneu_sweep_summary *sm = &t->sm;
  ++sm->npoints;
  if (p->status) {
    ++sm->failed;
    return;
  }
  ++t->ran;
  if (!t->have_first) {
    t->first = *p;
    t->have_first = 1;
  } else if (p->res.stats.steps != t->first.res.stats.steps || p->res.x_stop != t->first.res.x_stop) {
    t->same = 0;
  }
  if (!p->res.stopped) {
    ++sm->moving;
    return;
  }
  ++sm->at_rest;
  sm->error_lo = fmin(sm->error_lo, p->res.error_held); /* the worst over the dwell */
  sm->error_hi = fmax(sm->error_hi, p->res.error_held);
  /* positioned within the accuracy (held, valves final); INFINITY: any point at rest */
  if (!isinf(sm->accuracy) && !pneu_result_within(&p->res, sm->accuracy)) return;
  ++sm->within;
  if (!t->have_best || p->res.t_stop < t->best.res.t_stop) {
    t->best = *p;
    t->have_best = 1;
    sm->best = index;
  }
}

pneu_sweep_summary pneu_sweep_tally_summary(const pneu_sweep_tally *t) {
  pneu_sweep_summary sm = t->sm;
  if (!t->have_best) sm.best = sm.npoints;
  sm.all_same = t->same && t->ran >= 2;
  return sm;
}

pneu_sweep_summary pneu_sweep_summarise(const pneu_sweep_point *pt, size_t n, double accuracy) {
  pneu_sweep_tally *t = malloc(sizeof *t);
  pneu_sweep_summary sm = {.npoints = n, .accuracy = accuracy, .best = n, .error_lo = INFINITY,
                           .error_hi = -INFINITY};
  if (!t) return sm; /* out of memory: an empty summary */
  pneu_sweep_tally_init(t, accuracy);
  for (size_t i = 0; i < n; ++i) pneu_sweep_tally_add(t, &pt[i], i);
  sm = pneu_sweep_tally_summary(t);
  free(t);
  return sm;
}
