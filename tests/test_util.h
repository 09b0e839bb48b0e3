/* Shared helpers for the cmocka tests: assertions that print both values and the tolerance. */
#ifndef PNEU_TEST_UTIL_H
#define PNEU_TEST_UTIL_H

#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <cmocka.h>

/** |a - b| <= tol, else fail printing a, b, |a-b| and tol. */
#define assert_close(a, b, tol)                                                           \
  do {                                                                                    \
    double a_ = (a), b_ = (b), t_ = (tol);                                                \
    if (!(fabs(a_ - b_) <= t_)) {                                                         \
      print_error("%s = %.10g, %s = %.10g, |diff| = %.3g > tol %.3g\n", #a, a_, #b, b_,   \
                  fabs(a_ - b_), t_);                                                     \
      fail();                                                                             \
    }                                                                                     \
  } while (0)

/** |a - b| <= rel * max(|a|, |b|), else fail. */
#define assert_rel(a, b, rel)                                                             \
  do {                                                                                    \
    double a_ = (a), b_ = (b), r_ = (rel);                                                \
    double s_ = fmax(fabs(a_), fabs(b_));                                                 \
    if (!(fabs(a_ - b_) <= r_ * s_)) {                                                    \
      print_error("%s = %.10g, %s = %.10g, rel diff = %.3g > rel tol %.3g\n", #a, a_, #b, \
                  b_, s_ > 0 ? fabs(a_ - b_) / s_ : 0.0, r_);                             \
      fail();                                                                             \
    }                                                                                     \
  } while (0)

/** a < b (strict), else fail printing both. */
#define assert_lt(a, b)                                                                   \
  do {                                                                                    \
    double a_ = (a), b_ = (b);                                                            \
    if (!(a_ < b_)) {                                                                     \
      print_error("expected %s < %s: %.10g vs %.10g\n", #a, #b, a_, b_);                  \
      fail();                                                                             \
    }                                                                                     \
  } while (0)

#ifdef PNEUDRIVE_H
/** A netlist component NAME of type TYPE, its ports a, b and its parameter group (strings, ""
 * for none). */
static inline pneu_component_def test_comp(const char *name, const char *type, const char *a,
                                           const char *b, const char *params) {
  pneu_component_def d;
  memset(&d, 0, sizeof d);
  snprintf(d.name, sizeof d.name, "%s", name);
  snprintf(d.type, sizeof d.type, "%s", type);
  snprintf(d.a, sizeof d.a, "%s", a);
  snprintf(d.b, sizeof d.b, "%s", b);
  snprintf(d.params, sizeof d.params, "%s", params);
  return d;
}

/** Body NAME's cylinder appended to d: chambers NAME_1 (volume NAME.side1) and NAME_2
 * (NAME.side2) and an open restriction NAME_fill (group valve.supply) from the supply Pm into
 * NAME_1; the body itself is the caller's. */
static inline void test_cylinder_chambers(pneu_netlist_def *d, const char *name) {
  char c1[24], c2[24], fill[24];
  snprintf(c1, sizeof c1, "%s_1", name);
  snprintf(c2, sizeof c2, "%s_2", name);
  snprintf(fill, sizeof fill, "%s_fill", name);
  pneu_component_def ch = test_comp(c1, "chamber", "", "", "");
  snprintf(ch.volume, sizeof ch.volume, "%.24s.side1", name);
  d->c[d->n++] = ch;
  ch = test_comp(c2, "chamber", "", "", "");
  snprintf(ch.volume, sizeof ch.volume, "%.24s.side2", name);
  d->c[d->n++] = ch;
  pneu_component_def r = test_comp(fill, "restriction", "Pm", c1, "valve.supply");
  snprintf(r.open, sizeof r.open, "open");
  d->c[d->n++] = r;
}

/** The index of trace column NAME; fails the test if there is none. */
static inline int test_col(const pneu_trace *tr, const char *name) {
  const int k = pneu_trace_column_find(tr, name);
  if (k < 0) fail_msg("no column %s", name);
  return k;
}

/** Defaults overlaid with examples/NAME; fails the test with the loader's message. */
static inline void load_example(pneu_params *p, const char *name) {
  pneu_error err;
  char path[512];
  snprintf(path, sizeof path, "%s/examples/%s", PNEU_SOURCE_DIR, name);
  pneu_params_default(p);
  if (pneu_params_load_file(p, path, &err)) {
    print_error("%s\n", err.message);
    fail();
  }
}

/** Defaults overlaid with tests/data/NAME; fails the test with the loader's message. */
static inline void load_test_data(pneu_params *p, const char *name) {
  pneu_error err;
  char path[512];
  snprintf(path, sizeof path, "%s/tests/data/%s", PNEU_SOURCE_DIR, name);
  pneu_params_default(p);
  if (pneu_params_load_file(p, path, &err)) {
    print_error("%s\n", err.message);
    fail();
  }
}

/** The first event of kind whose description contains what, NULL if none. */
static inline const pneu_event *find_event_of(const pneu_trace *tr, int kind, const char *what) {
  for (size_t i = 0; i < tr->nevents; ++i)
    if ((int)tr->events[i].kind == kind && strstr(tr->events[i].what, what)) return &tr->events[i];
  return NULL;
}

/** One cycle of p into a fresh trace tr (caller frees it); fails the test with the message. */
static inline void run_cycle(const pneu_params *p, pneu_trace *tr, pneu_result *r) {
  pneu_error err;
  pneu_sim *s = NULL;
  pneu_trace_init(tr);
  if (pneu_sim_create(&s, p, &err) || pneu_sim_run(s, tr, r, &err)) {
    pneu_sim_destroy(s);
    print_error("%s\n", err.message);
    fail();
  }
  pneu_sim_destroy(s);
}

/** A documented deviation from the article: a feature of examples/paper_targets.json and the
 * wider bound |model - article| it is held to (so a regression that worsens it still fails). */
typedef struct target_bound {
  const char *feature;
  double bound;
} target_bound;

/** Every target of examples/paper_targets.json against the run (tr, r), a line each: within the
 * article's tolerance, or within its entry's bound in wide[0..nwide). Returns how many are
 * outside what is allowed; *missed (if not NULL): how many are outside the article's tolerance. */
static inline int check_paper_targets(const char *label, const pneu_trace *tr,
                                      const pneu_result *r, const target_bound *wide,
                                      size_t nwide, int *missed) {
  pneu_error err;
  pneu_fit_target tg[PNEU_FIT_MAX_TARGETS];
  int n;
  assert_int_equal(pneu_fit_load_targets(PNEU_SOURCE_DIR "/examples/paper_targets.json", tg,
                                         PNEU_FIT_MAX_TARGETS, &n, &err), PNEU_OK);
  int bad = 0, out = 0;
  for (int i = 0; i < n; ++i) {
    double v, lim = tg[i].tol;
    int present;
    for (size_t k = 0; k < nwide; ++k)
      if (strcmp(wide[k].feature, tg[i].feature) == 0) lim = wide[k].bound;
    assert_int_equal(pneu_fit_feature(tg[i].feature, tr, r, &v, &present), PNEU_OK);
    const int ok = present && fabs(v - tg[i].value) <= lim;
    const int in_tol = present && fabs(v - tg[i].value) <= tg[i].tol;
    print_message("%-26s %-24s model %10.5g  article %10.5g  tol %8.3g  allowed %8.3g %s\n",
                  label, tg[i].feature, v, tg[i].value, tg[i].tol, lim,
                  in_tol ? "met" : ok ? "deviation (documented)" : "FAIL");
    bad += !ok;
    out += !in_tol;
  }
  if (missed) *missed = out;
  return bad;
}
#endif

#endif
