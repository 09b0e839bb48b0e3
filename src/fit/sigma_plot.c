/*
 * The switching function of the direct method's solution (pneu_plot_switching,
 * include/pneudrive/study_plot.h; src/fit/ocp_direct.c, docs/optimal.md §3a), drawn with the
 * figures' kit (src/io/plot_kit.h): (a) σ(t) = ∂H/∂s from the costate, (b) the spool's rate
 * where it moves at a rate of the grid.
 */
#include <math.h>
#include <string.h>

#include "io/plot_kit.h"
#include "io/plot_labels.h"
#include "pneudrive/study_plot.h"

typedef struct sigma_fig {
  const pneu_optimal_direct *d;
  const char *title;
  double t0, t1, s0, s1;
  double chr, line_width;
} sigma_fig;

/* A panel of the figure: curve y(t) of colour `color` over [t0, t1] x [w0, w1] in the
 * viewport's rows y0..y1, framed, with its axis label and its tag above. */
static void sigma_panel(const sigma_fig *f, double y0, double y1, double w0, double w1,
                        const char *xopt, const PLFLT *t, const PLFLT *y, int color,
                        const char *left, const char *tag) {
  plvpor(0.1, 0.95, y0, y1);
  plwind(f->t0, f->t1, w0, w1);
  labels_frame();
  plcol0(C_GRID);
  plbox("g", 0.0, 0, "g", 0.0, 0);
  plcol0(C_FG);
  plbox(xopt, 0.0, 0, "bcnstv", 0.0, 0);
  const PLFLT zx[2] = {f->t0, f->t1}, zy[2] = {0.0, 0.0};
  plline(2, zx, zy);
  plcol0(color);
  plwidth(f->line_width);
  plline(f->d->sigma_n, t, y);
  plwidth(1.0);
  plcol0(C_FG);
  label_mtex("l", 5.0, 0.5, 0.5, left);
  label_mtex("t", 1.1, 0.0, 0.0, tag);
}

static void draw_sigma(const void *ctx) {
  const sigma_fig *f = ctx;
  const pneu_optimal_direct *d = f->d;
  PLFLT t[PNEU_OCP_SIGMA], s[PNEU_OCP_SIGMA], r[PNEU_OCP_SIGMA];
  for (int i = 0; i < d->sigma_n; ++i) t[i] = d->sigma_t[i], s[i] = d->sigma[i], r[i] = d->sigma_rate[i];
  pladv(0);
  plschr(0.0, f->chr);
  sigma_panel(f, 0.5, f->title ? 0.88 : 0.93, f->s0, f->s1, "bcst", t, s, C_CURVE,
              "σ = ∂H/∂s = r·λ_u", "(a) the switching function from the costate");
  if (f->title) {
    plschr(0.0, 1.15 * f->chr);
    label_mtex("t", 2.6, 0.5, 0.5, f->title);
    plschr(0.0, f->chr);
  }
  sigma_panel(f, 0.12, 0.4, -1.25, 1.25, "bcnst", t, r, C_CURVE + 1,
              "rate s (0: spool at rest)",
              "(b) the spool's rate; the minimum principle: s = -sign σ");
  label_mtex("b", 3.0, 0.5, 0.5, "time t [s]");
}

pneu_status pneu_plot_switching(const pneu_optimal_direct *d, const char *path,
                                const pneu_plot_options *opt, pneu_error *err) {
  if (!d || !path || !*path)
    return pneu_error_set(err, PNEU_EINVAL, "write switching-function plot: no result or path");
  if (d->sigma_n < 2)
    return pneu_error_set(err, PNEU_EINVAL,
                          "cannot write plot %s: no switching function (the direct method "
                          "found no positioned command)",
                          path);
  plot_page pg;
  pneu_status st = plot_page_of(path, opt, &pg, err);
  if (st != PNEU_OK) return st;
  sigma_fig f = {.d = d, .title = pg.title, .chr = 0.8, .line_width = plot_line_width(&pg)};
  double lo = 0.0, hi = 0.0;
  for (int i = 0; i < d->sigma_n; ++i) lo = fmin(lo, d->sigma[i]), hi = fmax(hi, d->sigma[i]);
  const double span = fmax(hi - lo, 1e-9);
  f.t0 = d->sigma_t[0];
  f.t1 = d->sigma_t[d->sigma_n - 1];
  if (!(f.t1 > f.t0)) f.t1 = f.t0 + 1e-3;
  f.s0 = lo - 0.08 * span;
  f.s1 = hi + 0.08 * span;
  return plot_render(path, &pg, draw_sigma, &f, err);
}
