/*
 * The charts of the parameter studies (include/pneudrive/study_plot.h), drawn with the figures'
 * kit (src/io/plot_kit.h: palette, page, renderer, legend), here in the fitting layer because
 * they read its types (pneu_sweep_point, pneu_robust_summary, pneu_delay_point); the io layer
 * below knows none of them.
 *
 * Sweep chart: over one axis, the cycle time at rest (left axis) and the positioning error
 * (right axis, with the accuracy band) against the axis value; over two axes, a map of the
 * cycle time with a colour bar, the accuracy contour and the shortest cycle marked. Points
 * that did not come to rest or failed are grey.
 *
 * Robustness chart: histograms of the cycle time and of the error, and the error against the
 * most influential disturbance.
 *
 * Delay chart: the cycle time of each scheme against the on/off valves' switching delay.
 */
#define _POSIX_C_SOURCE 200809L

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "io/plot_kit.h"
#include "io/plot_labels.h"
#include "pneudrive/io.h" /* pneu_unit_out_of */
#include "pneudrive/study_plot.h"

/* ---- sweep charts ------------------------------------------------------------------------- */

/* A swept axis as drawn: in a display unit (mm for m, bar for Pa, else SI) on its grid. */
typedef struct chart_axis {
  char title[160]; /* "control.x_slow [mm]" */
  char unit[24];   /* "mm" */
  double lo, step; /* display value of grid index k: lo + k step (step 0 for one value) */
  int n;
  double w0, w1; /* window: the grid and half a step each side (one value: +-10 %) */
} chart_axis;

typedef struct sweep_chart {
  const pneu_sweep_point *pt;
  size_t n;
  int naxes;
  chart_axis ax[2];
  double accuracy; /* [m]; INFINITY: none */
  double zclip;    /* 2 axes: the colour scale's top, t_stop's 95th percentile, if a few long
                      cycles would stretch it (INFINITY: not clipped) */
  double zmax;     /* the longest cycle at rest */
  char zlabel[160]; /* the colour bar's label, saying where it is clipped */
  const char *title;
  char counts[160];  /* the points at rest, within the accuracy, not at rest, failed */
  char shortest[256]; /* the shortest cycle within the accuracy and where it is */
  size_t best;       /* shortest cycle at rest within the accuracy; n if none */
  size_t count[3];   /* points at rest, not at rest, failed */
  size_t within;     /* points at rest within the accuracy */
  double chr, line_width;
  /* scratch, allocated by pneu_plot_sweep */
  PLFLT *xs, *ys;  /* n each */
  PLFLT *z, *f;    /* 2 axes: t_stop [s] (-inf where not at rest), error / accuracy (filled
                      in from the neighbours where not at rest) */
  PLFLT_VECTOR *zrow, *frow; /* ax[0].n rows of z and f (the second axis runs along a row) */
} sweep_chart;

enum { P_REST = 0, P_MOVING = 1, P_FAILED = 2 };

/* At rest, not at rest by t_end, or failed: the classes of pneu_sweep_summarise. */
static int point_kind(const pneu_sweep_point *p) {
  if (p->status != PNEU_OK) return P_FAILED;
  return p->res.stopped ? P_REST : P_MOVING;
}

static double grid_value(const chart_axis *a, int k) { return a->lo + k * a->step; }

/* The SI unit of a range's parameter: the one its parse found (an instance's own parameter,
 * netlist.NAME.KEY), else the table's; NULL if it is no real parameter. */
static const char *range_unit(const pneu_fit_free *r) {
  if (r->unit[0]) return r->unit;
  const pneu_param_info *in = pneu_param_find(r->key);
  return in && in->kind == PNEU_PARAM_REAL ? in->unit : NULL;
}

/* A swept or disturbed parameter's axis unit: the engineering one by the one table of output
 * units (mm for m, bar for Pa; pneu_unit_out_of, pneudrive/io.h) where it is a plain scale,
 * else the SI one ("-" for a pure number); returns the scale. */
static double axis_unit(const char *si_unit, const char **unit) {
  pneu_unit_out u;
  pneu_unit_out_of(si_unit, PNEU_UNITS_ENGINEERING, 0, 0, &u);
  if (u.offset != 0.0) { /* degC: not a scale */
    *unit = si_unit;
    return 1.0;
  }
  *unit = strcmp(u.name, "1") == 0 ? "-" : u.name;
  return u.scale;
}

static void chart_axis_init(chart_axis *a, const pneu_sweep_axis *ax, const char *si_unit) {
  const char *unit;
  const double scale = axis_unit(si_unit, &unit);
  snprintf(a->unit, sizeof a->unit, "%s", unit);
  snprintf(a->title, sizeof a->title, "%s [%s]", ax->range.key, unit);
  a->n = ax->n;
  a->lo = scale * ax->range.lo;
  a->step = ax->n > 1 ? scale * (ax->range.hi - ax->range.lo) / (ax->n - 1) : 0.0;
  if (ax->n > 1) {
    a->w0 = a->lo - 0.5 * a->step;
    a->w1 = grid_value(a, ax->n - 1) + 0.5 * a->step;
  } else {
    double h = a->lo != 0 ? 0.1 * fabs(a->lo) : 1.0;
    a->w0 = a->lo - h;
    a->w1 = a->lo + h;
  }
}

/* Cell of grid index k on an axis: [lo + (k - 1/2) step, lo + (k + 1/2) step], or the window. */
static void cell_of(const chart_axis *a, int k, double *c0, double *c1) {
  if (a->n > 1) {
    *c0 = grid_value(a, k) - 0.5 * a->step;
    *c1 = grid_value(a, k) + 0.5 * a->step;
  } else {
    *c0 = a->w0;
    *c1 = a->w1;
  }
}

/* A study's heading above the viewport: its title (may be NULL), the line of counts `at`
 * character heights above the top and, if not NULL, the shortest cycle's line below it. */
static void study_heading(const char *title, double chr, const char *counts, double at,
                          const char *shortest) {
  plcol0(C_FG);
  if (title) {
    plschr(0.0, 1.15 * chr);
    label_mtex("t", 3.3, 0.5, 0.5, title);
  }
  plschr(0.0, 0.8 * chr);
  label_mtex("t", at, 0.5, 0.5, counts);
  if (shortest) label_mtex("t", 1.0, 0.5, 0.5, shortest);
  plschr(0.0, chr);
}

/* Title and the two summary lines above the viewport. */
static void chart_heading(const sweep_chart *c) {
  study_heading(c->title, c->chr, c->counts, 2.45, c->shortest);
}


/* One axis: the cycle time at rest [s] on the left, the positioning error [mm] on the right,
 * against the axis value; points not at rest or failed are grey columns with a marker at the
 * bottom, and break the curves. */
static void draw_sweep_1d(const void *ctx) {
  const sweep_chart *c = ctx;
  const chart_axis *a = &c->ax[0];
  const int acc = isfinite(c->accuracy), markers = a->n <= 200;
  const double dl = 1e3 * c->accuracy;
  double tlo = INFINITY, thi = -INFINITY, elo = INFINITY, ehi = -INFINITY;
  for (size_t i = 0; i < c->n; ++i) {
    if (point_kind(&c->pt[i]) != P_REST) continue;
    tlo = fmin(tlo, c->pt[i].res.t_stop);
    thi = fmax(thi, c->pt[i].res.t_stop);
    elo = fmin(elo, 1e3 * c->pt[i].res.error);
    ehi = fmax(ehi, 1e3 * c->pt[i].res.error);
  }
  if (acc) {
    elo = fmin(elo, -dl);
    ehi = fmax(ehi, dl);
  }
  double ylo = 0.0, yhi = 1.0, rlo = -1.0, rhi = 1.0;
  plot_pad_range(tlo, thi, 0.08, &ylo, &yhi);
  plot_pad_range(elo, ehi, 0.08, &rlo, &rhi);
  ylo -= 0.06 * (yhi - ylo); /* room for the markers of points not at rest */

  pladv(0);
  plschr(0.0, c->chr);
  plvpor(0.085, 0.71, 0.10, 0.85);
  plwind(a->w0, a->w1, ylo, yhi);
  labels_frame();
  for (size_t i = 0; i < c->n; ++i) /* columns of the points not at rest */
    if (point_kind(&c->pt[i]) != P_REST) {
      double c0, c1;
      cell_of(a, (int)i, &c0, &c1);
      plcol0(C_NOREST_COL);
      plot_fill_rect(c0, ylo, c1, yhi);
    }
  if (acc) { /* the accuracy band on the error axis */
    plwind(a->w0, a->w1, rlo, rhi);
    plcol0(C_BAND);
    plot_fill_rect(a->w0, -dl, a->w1, dl);
    plwind(a->w0, a->w1, ylo, yhi);
  }
  plcol0(C_GRID);
  plbox("g", 0.0, 0, "g", 0.0, 0);
  plcol0(C_FG);
  plbox("bcnst", 0.0, 0, "bnstv", 0.0, 0);
  plschr(0.0, 0.9 * c->chr);
  label_mtex("b", 3.2, 0.5, 0.5, a->title);
  plcol0(C_CURVE + 0);
  label_mtex("l", 4.8, 0.5, 0.5, "cycle time at rest t_stop [s]");
  plschr(0.0, c->chr);
  chart_heading(c);

  /* t_stop: one polyline per run of points at rest */
  PLINT m = 0;
  plwidth(c->line_width);
  for (size_t i = 0; i <= c->n; ++i) {
    if (i < c->n && point_kind(&c->pt[i]) == P_REST) {
      c->xs[m] = grid_value(a, (int)i);
      c->ys[m++] = c->pt[i].res.t_stop;
      continue;
    }
    plcol0(C_CURVE + 0);
    if (m > 1) plline(m, c->xs, c->ys);
    if (markers) plot_glyphs(m, c->xs, c->ys, "●", C_CURVE + 0, 0.55, c->chr);
    m = 0;
  }
  plwidth(1.0);
  /* markers of the points not at rest (○) and failed (×) along the bottom */
  for (int kind = P_MOVING; kind <= P_FAILED; ++kind) {
    m = 0;
    for (size_t i = 0; i < c->n; ++i)
      if (point_kind(&c->pt[i]) == kind) {
        c->xs[m] = grid_value(a, (int)i);
        c->ys[m++] = ylo + 0.035 * (yhi - ylo);
      }
    plot_glyphs(m, c->xs, c->ys, kind == P_MOVING ? "○" : "×", kind == P_MOVING ? C_STAGE : C_FG,
           0.8, c->chr);
  }
  if (c->best < c->n) {
    PLFLT bx = grid_value(a, (int)c->best), by = c->pt[c->best].res.t_stop;
    plot_glyphs(1, &bx, &by, "★", C_FG, 1.45, c->chr);
    plot_glyphs(1, &bx, &by, "★", C_BEST, 1.2, c->chr);
  }

  /* the error on the right axis */
  plwind(a->w0, a->w1, rlo, rhi);
  if (acc) {
    plcol0(C_CURVE + 1);
    pllsty(2);
    pljoin(a->w0, -dl, a->w1, -dl);
    pljoin(a->w0, dl, a->w1, dl);
    pllsty(1);
  } else if (rlo < 0 && rhi > 0) {
    plcol0(C_STAGE);
    pllsty(2);
    pljoin(a->w0, 0.0, a->w1, 0.0);
    pllsty(1);
  }
  plcol0(C_FG);
  plbox("", 0.0, 0, "cmstv", 0.0, 0);
  plschr(0.0, 0.9 * c->chr);
  plcol0(C_CURVE + 1);
  label_mtex("r", 4.8, 0.5, 0.5, "positioning error [mm]");
  plschr(0.0, c->chr);
  plwidth(c->line_width);
  m = 0;
  for (size_t i = 0; i <= c->n; ++i) {
    if (i < c->n && point_kind(&c->pt[i]) == P_REST) {
      c->xs[m] = grid_value(a, (int)i);
      c->ys[m++] = 1e3 * c->pt[i].res.error;
      continue;
    }
    plcol0(C_CURVE + 1);
    pllsty(3);
    if (m > 1) plline(m, c->xs, c->ys);
    pllsty(1);
    if (markers) plot_glyphs(m, c->xs, c->ys, "■", C_CURVE + 1, 0.5, c->chr);
    m = 0;
  }
  plwidth(1.0);

  plot_legend l = {0};
  char band[64];
  plot_legend_add(&l, "t_stop (left)", C_CURVE + 0, 1, c->line_width, markers ? "●" : NULL, -1);
  plot_legend_add(&l, "error (right)", C_CURVE + 1, 3, c->line_width, markers ? "■" : NULL, -1);
  if (acc) {
    snprintf(band, sizeof band, "|error| ≤ %.3g mm", dl);
    plot_legend_add(&l, band, C_CURVE + 1, 0, 1.0, NULL, C_BAND);
  }
  if (c->count[P_MOVING]) plot_legend_add(&l, "not at rest", C_STAGE, 0, 1.0, "○", -1);
  if (c->count[P_FAILED]) plot_legend_add(&l, "failed (see the CSV)", C_FG, 0, 1.0, "×", -1);
  if (c->best < c->n) plot_legend_add(&l, "shortest cycle", C_BEST, 0, 1.0, "★", -1);
  plot_legend_draw(&l, c->chr, 0.10);
}

/* Cell corner index k (0 .. n) to its edge: the image's transform (plimagefr without one puts
 * the cells elsewhere: corner k at xmin + k (xmax - xmin) / (n - 1)). */
static double corner_value(const chart_axis *a, PLFLT k) {
  return a->n > 1 ? a->lo + (k - 0.5) * a->step : a->w0 + k * (a->w1 - a->w0);
}

static void corner_to_world(PLFLT i, PLFLT j, PLFLT *x, PLFLT *y, PLPointer data) {
  const sweep_chart *c = data;
  *x = corner_value(&c->ax[0], i);
  *y = corner_value(&c->ax[1], j);
}

/* Grid index (i, j) to the axes' values: plcont's transform. */
static void grid_to_world(PLFLT i, PLFLT j, PLFLT *x, PLFLT *y, PLPointer data) {
  const sweep_chart *c = data;
  *x = c->ax[0].lo + i * c->ax[0].step;
  *y = c->ax[1].lo + j * c->ax[1].step;
}

/* The cells of the points not at rest (light grey) or failed (grey), a little larger than a
 * cell so that no seam shows between neighbours. */
static void grey_cells(const sweep_chart *c) {
  const chart_axis *ax = &c->ax[0], *ay = &c->ax[1];
  const double gx = 0.004 * (ax->w1 - ax->w0), gy = 0.004 * (ay->w1 - ay->w0);
  for (int i = 0; i < ax->n; ++i)
    for (int j = 0; j < ay->n; ++j) {
      int kind = point_kind(&c->pt[(size_t)i * (size_t)ay->n + (size_t)j]);
      if (kind == P_REST) continue;
      double x0, x1, y0, y1;
      cell_of(ax, i, &x0, &x1);
      cell_of(ay, j, &y0, &y1);
      plcol0(kind == P_FAILED ? C_FAILED : C_MOVING);
      plot_fill_rect(x0 - gx, y0 - gy, x1 + gx, y1 + gy);
    }
}

/* Two axes: a map of t_stop (first axis on x, second on y, one cell per point) with its colour
 * bar; points not at rest or failed grey; with an accuracy, the contours error = +-accuracy
 * (together |error| = accuracy, the error at the stop) and a dot on every point positioned
 * within it (held over the dwell with its valves final: pneu_result_within, the summary's
 * count); the shortest cycle (within the accuracy) marked. */
static void draw_sweep_2d(const void *ctx) {
  const sweep_chart *c = ctx;
  const chart_axis *ax = &c->ax[0], *ay = &c->ax[1];
  const int acc = isfinite(c->accuracy) && c->count[P_REST] > 0;
  double zlo = INFINITY, zhi = -INFINITY;
  for (size_t i = 0; i < c->n; ++i)
    if (point_kind(&c->pt[i]) == P_REST) {
      zlo = fmin(zlo, c->pt[i].res.t_stop);
      zhi = fmax(zhi, c->pt[i].res.t_stop);
    }
  if (zhi > c->zclip) zhi = c->zclip; /* the longer cycles take the top colour */
  const int any = plot_pad_range(zlo, zhi, 0.0, &zlo, &zhi);
  if (!any) {
    zlo = 0.0;
    zhi = 1.0;
  }
  /* cmap1: viridis, dark = short cycle */
  static const PLFLT pos[] = {0.0, 0.25, 0.5, 0.75, 1.0};
  static const PLFLT r[] = {68 / 255.0, 59 / 255.0, 33 / 255.0, 94 / 255.0, 253 / 255.0};
  static const PLFLT g[] = {1 / 255.0, 82 / 255.0, 145 / 255.0, 201 / 255.0, 231 / 255.0};
  static const PLFLT b[] = {84 / 255.0, 139 / 255.0, 140 / 255.0, 98 / 255.0, 37 / 255.0};
  plscmap1n(256);
  plscmap1l(1, 5, pos, r, g, b, NULL);

  pladv(0);
  plschr(0.0, c->chr);
  plvpor(0.085, 0.64, 0.10, 0.85);
  plwind(ax->w0, ax->w1, ay->w0, ay->w1);
  labels_frame();
  if (any)
    plimagefr(c->zrow, ax->n, ay->n, ax->w0, ax->w1, ay->w0, ay->w1, zlo, zhi, zlo, zhi,
              corner_to_world, (PLPointer)c);
  const int contours = acc && ax->n >= 2 && ay->n >= 2;
  if (contours) { /* error = -DL and +DL, white under black; drawn into the grey cells too */
    static const PLFLT level[2] = {-1.0, 1.0};
    plcol0(C_BG);
    plwidth(3.2 * c->line_width);
    plcont(c->frow, ax->n, ay->n, 1, ax->n, 1, ay->n, level, 2, grid_to_world, (PLPointer)c);
    plcol0(C_FG);
    plwidth(1.4 * c->line_width);
    plcont(c->frow, ax->n, ay->n, 1, ax->n, 1, ay->n, level, 2, grid_to_world, (PLPointer)c);
    plwidth(1.0);
  }
  grey_cells(c); /* over the contours: they end where the points at rest end */
  if (acc && c->n <= 2500) { /* the points within the accuracy: white dots ringed in black */
    PLINT m = 0;
    for (int i = 0; i < ax->n; ++i)
      for (int j = 0; j < ay->n; ++j) {
        const pneu_sweep_point *p = &c->pt[(size_t)i * (size_t)ay->n + (size_t)j];
        if (point_kind(p) != P_REST || !pneu_result_within(&p->res, c->accuracy)) continue;
        c->xs[m] = grid_value(ax, i);
        c->ys[m++] = grid_value(ay, j);
      }
    plot_glyphs(m, c->xs, c->ys, "●", C_FG, 0.6, c->chr);
    plot_glyphs(m, c->xs, c->ys, "●", C_BG, 0.42, c->chr);
  }
  if (c->best < c->n) {
    size_t i = c->best / (size_t)ay->n, j = c->best % (size_t)ay->n;
    PLFLT bx = grid_value(ax, (int)i), by = grid_value(ay, (int)j);
    plot_glyphs(1, &bx, &by, "★", C_FG, 1.9, c->chr);
    plot_glyphs(1, &bx, &by, "★", C_BEST, 1.55, c->chr);
  }
  plcol0(C_FG);
  plbox("bcnst", 0.0, 0, "bcnstv", 0.0, 0);
  plschr(0.0, 0.9 * c->chr);
  label_mtex("b", 3.2, 0.5, 0.5, ax->title);
  label_mtex("l", 4.8, 0.5, 0.5, ay->title);
  plschr(0.0, c->chr);
  chart_heading(c);

  /* the colour bar of t_stop */
  PLFLT cw, ch;
  PLINT label_opts[1] = {PL_COLORBAR_LABEL_RIGHT}, sub_ticks[1] = {0}, n_values[1] = {2};
  const char *labels[1] = {c->zlabel}, *axis_opts[1] = {"bcvtm"};
  PLFLT ticks[1] = {0.0}, range[2] = {zlo, zhi};
  PLFLT_VECTOR values[1] = {range};
  plschr(0.0, 0.9 * c->chr);
  plcolorbar(&cw, &ch, PL_COLORBAR_IMAGE,
             PL_POSITION_RIGHT | PL_POSITION_OUTSIDE | PL_POSITION_VIEWPORT, 0.02, 0.0, 0.035,
             1.0, C_BG, C_FG, 1, 0.0, 0.0, C_FG, 1.0, 1, label_opts, labels, 1, axis_opts,
             ticks, sub_ticks, n_values, values);
  { /* the bar, its tick labels and its label, to the right of the map */
    PLFLT vx0, vx1, vy0, vy1;
    plgvpd(&vx0, &vx1, &vy0, &vy1);
    labels_add(PLOT_BOX_LEGEND, -1, vx1 + 0.02 * (vx1 - vx0), vy0,
               vx1 + (0.02 + cw) * (vx1 - vx0), vy1, "colour bar");
  }
  plschr(0.0, c->chr);

  plot_legend l = {0};
  char cont[64], within[64];
  if (c->count[P_MOVING]) plot_legend_add(&l, "not at rest", C_FG, 0, 1.0, NULL, C_MOVING);
  if (c->count[P_FAILED]) plot_legend_add(&l, "failed (see the CSV)", C_FG, 0, 1.0, NULL, C_FAILED);
  double flo = INFINITY, fhi = -INFINITY; /* error / accuracy at rest: which levels cross */
  for (size_t i = 0; contours && i < c->n; ++i)
    if (point_kind(&c->pt[i]) == P_REST) {
      flo = fmin(flo, c->pt[i].res.error / c->accuracy);
      fhi = fmax(fhi, c->pt[i].res.error / c->accuracy);
    }
  if ((flo < -1.0 && fhi > -1.0) || (flo < 1.0 && fhi > 1.0)) {
    snprintf(cont, sizeof cont, "|error| = %.3g mm", 1e3 * c->accuracy);
    plot_legend_add(&l, cont, C_FG, 1, 1.4 * c->line_width, NULL, -1);
  }
  if (acc && c->n <= 2500 && c->within > 0) {
    snprintf(within, sizeof within, "|error| ≤ %.3g mm", 1e3 * c->accuracy);
    plot_legend_add(&l, within, C_FG, 0, 1.0, "○", -1);
  }
  if (c->best < c->n) plot_legend_add(&l, "shortest cycle", C_BEST, 0, 1.0, "★", -1);
  plot_legend_draw(&l, c->chr, 0.23);
}

/* f at the points not at rest (mask 0) from their neighbours at rest, front by front (the mean
 * of the 4-neighbours already known), so that the contours of f are those of the points at
 * rest and cross no border of the grey cells on their own. known: scratch of n0 * n1. */
static void fill_unknown(PLFLT *f, unsigned char *known, int n0, int n1) {
  for (int changed = 1; changed;) {
    changed = 0;
    for (int pass = 0; pass < 2; ++pass) /* pass 0 finds the front, pass 1 makes it known */
      for (int i = 0; i < n0; ++i)
        for (int j = 0; j < n1; ++j) {
          size_t k = (size_t)i * (size_t)n1 + (size_t)j;
          if (pass == 1) {
            if (known[k] == 2) known[k] = 1;
            continue;
          }
          if (known[k]) continue;
          double sum = 0;
          int m = 0;
          const int di[4] = {-1, 1, 0, 0}, dj[4] = {0, 0, -1, 1};
          for (int d = 0; d < 4; ++d) {
            int a = i + di[d], b2 = j + dj[d];
            if (a < 0 || a >= n0 || b2 < 0 || b2 >= n1) continue;
            size_t q = (size_t)a * (size_t)n1 + (size_t)b2;
            if (known[q] != 1) continue;
            sum += f[q];
            ++m;
          }
          if (m) {
            f[k] = sum / m;
            known[k] = 2;
            changed = 1;
          }
        }
  }
}

static int cmp_double(const void *a, const void *b) {
  const double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

/* The map's colour scale: from the shortest cycle at rest to the longest, or, if the longest
 * lie far above the rest (the 95th percentile plus a tenth of the range below it), to the
 * 95th percentile (linear between order statistics), the longer cycles in its top colour, as
 * the colour bar's label says. c->xs: scratch of c->n. */
static void colour_scale(sweep_chart *c) {
  c->zclip = INFINITY;
  c->zmax = -INFINITY;
  snprintf(c->zlabel, sizeof c->zlabel, "cycle time at rest t_stop [s]");
  if (c->naxes != 2 || !c->xs) return;
  size_t m = 0;
  for (size_t i = 0; i < c->n; ++i)
    if (point_kind(&c->pt[i]) == P_REST) c->xs[m++] = c->pt[i].res.t_stop;
  if (m < 10) return;
  qsort(c->xs, m, sizeof *c->xs, cmp_double);
  const double r = 0.95 * (double)(m - 1), f = r - floor(r);
  const size_t k = (size_t)floor(r);
  const double p95 = c->xs[k] + (k + 1 < m ? f * (c->xs[k + 1] - c->xs[k]) : 0.0);
  c->zmax = c->xs[m - 1];
  if (!(c->zmax > p95 + 0.1 * (p95 - c->xs[0]))) return;
  c->zclip = p95;
  snprintf(c->zlabel, sizeof c->zlabel,
           "cycle time at rest t_stop [s]; top colour: ≥ %.3f s (95th percentile; max %.3f s)",
           p95, c->zmax);
}

pneu_status pneu_plot_sweep(const pneu_sweep_point *pts, const pneu_sweep_axis *axes, int naxes,
                            const pneu_sweep_summary *sm, const char *path,
                            const pneu_plot_options *opt, pneu_error *err) {
  if (!pts || !axes || !sm || !path || !*path)
    return pneu_error_set(err, PNEU_EINVAL,
                          "write sweep plot: no points, no axes, no summary or no path");
  if (naxes < 1 || naxes > 2)
    return pneu_error_set(err, PNEU_EINVAL,
                          "cannot write plot %s: a sweep over %d axes cannot be drawn; the chart "
                          "takes 1 or 2",
                          path, naxes);
  plot_page pg;
  pneu_status st = plot_page_of(path, opt, &pg, err);
  if (st != PNEU_OK) return st;
  const double accuracy = sm->accuracy;
  if (!(accuracy > 0))
    return pneu_error_set(err, PNEU_EINVAL,
                          "cannot write plot %s: accuracy %g m is not positive (INFINITY: none)",
                          path, accuracy);
  /* the grid's points (the last axis fastest), as many as the summary counted */
  size_t n = 1;
  for (int j = 0; j < naxes; ++j) {
    if (axes[j].n < 1 || (size_t)axes[j].n > PNEU_SWEEP_MAX_POINTS / n) {
      n = 0;
      break;
    }
    n *= (size_t)axes[j].n;
  }
  if (n == 0)
    return pneu_error_set(err, PNEU_EINVAL, "cannot write plot %s: the grid has no points or "
                          "more than %d", path, PNEU_SWEEP_MAX_POINTS);
  if (sm->npoints != n || sm->at_rest + sm->moving + sm->failed != n || sm->best > n)
    return pneu_error_set(err, PNEU_EINVAL, "cannot write plot %s: the summary counts %zu "
                          "points, the grid has %zu", path, sm->npoints, n);
  sweep_chart c;
  memset(&c, 0, sizeof c);
  c.pt = pts;
  c.n = n;
  c.naxes = naxes;
  c.accuracy = accuracy;
  c.title = pg.title;
  c.chr = 0.7;
  c.line_width = plot_line_width(&pg);
  for (int j = 0; j < naxes; ++j) {
    const char *unit = range_unit(&axes[j].range);
    if (!unit)
      return pneu_error_set(err, PNEU_EINVAL, "cannot write plot %s: %s is not a real parameter",
                            path, axes[j].range.key);
    if (axes[j].n > 1 && !(axes[j].range.lo < axes[j].range.hi))
      return pneu_error_set(err, PNEU_EINVAL, "cannot write plot %s: %s: bounds %g to %g do "
                            "not increase", path, axes[j].range.key, axes[j].range.lo,
                            axes[j].range.hi);
    chart_axis_init(&c.ax[j], &axes[j], unit);
  }

  /* counts and the shortest cycle at rest within the accuracy, from the summary */
  c.best = sm->best;
  c.within = sm->within;
  c.count[P_REST] = sm->at_rest;
  c.count[P_MOVING] = sm->moving;
  c.count[P_FAILED] = sm->failed;
  const int acc = isfinite(accuracy);
  char within_text[64] = "";
  if (acc) snprintf(within_text, sizeof within_text, " within ±%.3g mm", 1e3 * accuracy);
  if (acc)
    snprintf(c.counts, sizeof c.counts, "%zu point%s: %zu at rest (%zu%s), %zu not at rest, %zu "
             "failed", n, n == 1 ? "" : "s", c.count[P_REST], c.within, within_text,
             c.count[P_MOVING], c.count[P_FAILED]);
  else
    snprintf(c.counts, sizeof c.counts, "%zu point%s: %zu at rest, %zu not at rest, %zu failed",
             n, n == 1 ? "" : "s", c.count[P_REST], c.count[P_MOVING], c.count[P_FAILED]);
  if (c.best < n) {
    const pneu_sweep_point *b = &pts[c.best];
    const size_t nlast = (size_t)axes[naxes - 1].n;
    const int k0 = (int)(naxes == 2 ? c.best / nlast : c.best), k1 = (int)(c.best % nlast);
    int len = snprintf(c.shortest, sizeof c.shortest,
                       "shortest cycle%s: %.4f s (error %+.2f mm) at %.4g %s", within_text,
                       b->res.t_stop, 1e3 * b->res.error, grid_value(&c.ax[0], k0),
                       c.ax[0].unit);
    if (naxes == 2 && len > 0 && (size_t)len < sizeof c.shortest)
      snprintf(c.shortest + len, sizeof c.shortest - (size_t)len, ", %.4g %s",
               grid_value(&c.ax[1], k1), c.ax[1].unit);
  } else {
    snprintf(c.shortest, sizeof c.shortest, "no cycle at rest%s", within_text);
  }

  unsigned char *known = NULL;
  c.xs = malloc(n * sizeof *c.xs);
  colour_scale(&c);
  c.ys = malloc(n * sizeof *c.ys);
  if (naxes == 2) {
    c.z = malloc(n * sizeof *c.z);
    c.f = malloc(n * sizeof *c.f);
    c.zrow = malloc((size_t)axes[0].n * sizeof *c.zrow);
    c.frow = malloc((size_t)axes[0].n * sizeof *c.frow);
    known = malloc(n);
  }
  if (!c.xs || !c.ys || (naxes == 2 && (!c.z || !c.f || !c.zrow || !c.frow || !known))) {
    st = pneu_error_set(err, PNEU_ENOMEM, "write plot %s: out of memory", path);
  } else {
    if (naxes == 2) {
      for (size_t i = 0; i < n; ++i) {
        const int rest = point_kind(&pts[i]) == P_REST;
        c.z[i] = rest ? fmin(pts[i].res.t_stop, c.zclip) : -HUGE_VAL; /* -inf: not drawn */
        c.f[i] = rest && acc ? pts[i].res.error / accuracy : 0.0;
        known[i] = rest;
      }
      if (acc) fill_unknown(c.f, known, axes[0].n, axes[1].n);
      for (int k = 0; k < axes[0].n; ++k) {
        c.zrow[k] = c.z + (size_t)k * (size_t)axes[1].n;
        c.frow[k] = c.f + (size_t)k * (size_t)axes[1].n;
      }
    }
    st = plot_render(path, &pg, naxes == 1 ? draw_sweep_1d : draw_sweep_2d, &c, err);
  }
  free(c.xs);
  free(c.ys);
  free(c.z);
  free(c.f);
  free((void *)c.zrow);
  free((void *)c.frow);
  free(known);
  return st;
}

/* ---- robustness studies -------------------------------------------------------------------- */

enum { ROBUST_BINS = 30 };

typedef struct robust_chart {
  const pneu_sweep_point *pt;
  size_t n;
  const pneu_robust_summary *sm;
  const char *title;
  char counts[200], xtitle[160];
  double xscale; /* display value of the most influential disturbance = xscale * SI */
  int key;       /* its index */
  double chr, line_width;
  PLFLT *xs, *ys; /* n each */
} robust_chart;

/* A histogram of m values v (display units) in ROBUST_BINS bins over their padded range, in
 * the viewport given; `lines` (may be NULL) are dashed verticals at ±lines[0]. */
static void robust_hist(const robust_chart *c, const PLFLT *v, PLINT m, double vx0, double vx1,
                        double vy0, double vy1, const char *xtitle, const char *tag,
                        const double *lines, int color) {
  double lo = 0, hi = 1;
  double vmin = INFINITY, vmax = -INFINITY;
  for (PLINT i = 0; i < m; ++i) vmin = fmin(vmin, v[i]), vmax = fmax(vmax, v[i]);
  if (lines) vmin = fmin(vmin, -lines[0]), vmax = fmax(vmax, lines[0]);
  if (m == 0) vmin = 0, vmax = 1;
  plot_pad_range(vmin, vmax, 0.05, &lo, &hi);
  PLFLT x[ROBUST_BINS], y[ROBUST_BINS];
  const double w = (hi - lo) / ROBUST_BINS;
  double top = 1;
  for (int b = 0; b < ROBUST_BINS; ++b) x[b] = lo + b * w, y[b] = 0;
  for (PLINT i = 0; i < m; ++i) {
    int b = (int)floor((v[i] - lo) / w);
    if (b < 0) b = 0;
    if (b >= ROBUST_BINS) b = ROBUST_BINS - 1;
    y[b] += 1;
  }
  for (int b = 0; b < ROBUST_BINS; ++b) top = fmax(top, y[b]);
  plvpor(vx0, vx1, vy0, vy1);
  plwind(lo, hi, 0, 1.1 * top);
  labels_frame();
  plcol0(C_GRID);
  plbox("g", 0.0, 0, "g", 0.0, 0);
  plcol0(color);
  for (int b = 0; b < ROBUST_BINS; ++b)
    if (y[b] > 0) plot_fill_rect(x[b], 0, x[b] + w, y[b]);
  plcol0(C_FG);
  plbox("bcnst", 0.0, 0, "bcnstv", 0.0, 0);
  if (lines) { /* the band's edges, named at their top: outside the band if there is room */
    plcol0(C_CURVE + 1);
    pllsty(2);
    pljoin(-lines[0], 0, -lines[0], 1.1 * top);
    pljoin(lines[0], 0, lines[0], 1.1 * top);
    pllsty(1);
    plschr(0.0, 0.8 * c->chr);
    for (int side = -1; side <= 1; side += 2) {
      char name[48];
      snprintf(name, sizeof name, "%sΔL = %+.3g mm", side < 0 ? "−" : "+", side * lines[0]);
      const double gap = 0.01 * (hi - lo), ly = 1.02 * top;
      double lx = side * lines[0] + side * gap, just = side < 0 ? 1.0 : 0.0;
      plot_box b;
      labels_box_at(lx, ly, just, name, &b);
      if (!labels_free(&b, labels_current_frame())) { /* inside the band instead */
        lx = side * lines[0] - side * gap;
        just = 1.0 - just;
      }
      label_ptex(lx, ly, 1.0, 0.0, just, name);
    }
    plschr(0.0, c->chr);
  }
  plcol0(C_FG);
  plschr(0.0, 0.9 * c->chr);
  label_mtex("b", 3.2, 0.5, 0.5, xtitle);
  label_mtex("l", 3.6, 0.5, 0.5, "samples");
  label_mtex("t", 0.9, 0.0, 0.0, tag);
  plschr(0.0, c->chr);
}

static void draw_robust(const void *ctx) {
  const robust_chart *c = ctx;
  const pneu_robust_summary *sm = c->sm;
  const double dl = 1e3 * sm->accuracy;
  pladv(0);
  plschr(0.0, c->chr);
  /* heading */
  plvpor(0.08, 0.95, 0.55, 0.86);
  study_heading(c->title, c->chr, c->counts, 2.6, NULL);
  PLINT m = 0;
  for (size_t i = 0; i < c->n; ++i)
    if (!c->pt[i].status && c->pt[i].res.stopped) c->xs[m++] = c->pt[i].res.t_stop;
  robust_hist(c, c->xs, m, 0.08, 0.47, 0.58, 0.86, "cycle time at rest t_stop [s]", "(a)", NULL,
              C_CURVE + 0);
  m = 0;
  for (size_t i = 0; i < c->n; ++i)
    if (!c->pt[i].status && c->pt[i].res.stopped) c->xs[m++] = 1e3 * c->pt[i].res.error;
  robust_hist(c, c->xs, m, 0.56, 0.95, 0.58, 0.86, "positioning error [mm]", "(b)", &dl,
              C_CURVE + 2);

  /* (c) error against the most influential disturbance */
  double xlo = INFINITY, xhi = -INFINITY, elo = -dl, ehi = dl;
  for (size_t i = 0; i < c->n; ++i) {
    const double xv = c->xscale * c->pt[i].value[c->key];
    xlo = fmin(xlo, xv), xhi = fmax(xhi, xv);
    if (!c->pt[i].status && c->pt[i].res.stopped)
      elo = fmin(elo, 1e3 * c->pt[i].res.error), ehi = fmax(ehi, 1e3 * c->pt[i].res.error);
  }
  double x0 = 0, x1 = 1, y0 = -1, y1 = 1;
  plot_pad_range(xlo, xhi, 0.04, &x0, &x1);
  plot_pad_range(elo, ehi, 0.08, &y0, &y1);
  y0 -= 0.06 * (y1 - y0);
  plvpor(0.08, 0.80, 0.08, 0.44);
  plwind(x0, x1, y0, y1);
  labels_frame();
  plcol0(C_BAND);
  plot_fill_rect(x0, -dl, x1, dl);
  plcol0(C_GRID);
  plbox("g", 0.0, 0, "g", 0.0, 0);
  plcol0(C_FG);
  plbox("bcnst", 0.0, 0, "bcnstv", 0.0, 0);
  plschr(0.0, 0.9 * c->chr);
  label_mtex("b", 3.2, 0.5, 0.5, c->xtitle);
  label_mtex("l", 4.6, 0.5, 0.5, "positioning error [mm]");
  label_mtex("t", 0.9, 0.0, 0.0, "(c) the error against the most influential disturbance");
  plschr(0.0, c->chr);
  size_t bad = 0;
  m = 0;
  for (size_t i = 0; i < c->n; ++i) {
    const pneu_sweep_point *p = &c->pt[i];
    if (p->status || !p->res.stopped) {
      ++bad;
      continue;
    }
    c->xs[m] = c->xscale * p->value[c->key];
    c->ys[m++] = 1e3 * p->res.error;
  }
  const double scale = c->n > 2000 ? 0.3 : 0.5;
  plot_glyphs(m, c->xs, c->ys, "●", C_CURVE + 0, scale, c->chr);
  m = 0;
  for (size_t i = 0; i < c->n; ++i) {
    const pneu_sweep_point *p = &c->pt[i];
    if (!p->status && p->res.stopped) continue;
    c->xs[m] = c->xscale * p->value[c->key];
    c->ys[m++] = y0 + 0.03 * (y1 - y0);
  }
  plot_glyphs(m, c->xs, c->ys, "×", C_FAILED, 0.8, c->chr);
  plot_legend l = {0};
  char band[64];
  plot_legend_add(&l, "sample at rest", C_CURVE + 0, 0, 1.0, "●", -1);
  snprintf(band, sizeof band, "|error| ≤ %.3g mm", dl);
  plot_legend_add(&l, band, C_CURVE + 1, 0, 1.0, NULL, C_BAND);
  if (bad) plot_legend_add(&l, "failed or not at rest", C_FAILED, 0, 1.0, "×", -1);
  plot_legend_draw(&l, c->chr, 0.02);
}

pneu_status pneu_plot_robust(const pneu_sweep_point *pts, size_t n, const pneu_disturbance *dist,
                             int d, const pneu_robust_summary *sm, const char *path,
                             const pneu_plot_options *opt, pneu_error *err) {
  if (!pts || !dist || !sm || !path || !*path || n == 0)
    return pneu_error_set(err, PNEU_EINVAL,
                          "write robust plot: no samples, no disturbances, no summary or no path");
  if (d < 1 || d > PNEU_FIT_MAX_FREE || sm->n != n || !(sm->accuracy > 0))
    return pneu_error_set(err, PNEU_EINVAL, "cannot write plot %s: the summary counts %zu "
                          "samples of %d disturbances, given %zu", path, sm->n, d, n);
  plot_page pg;
  pneu_status st = plot_page_of(path, opt, &pg, err);
  if (st != PNEU_OK) return st;
  robust_chart c;
  memset(&c, 0, sizeof c);
  c.pt = pts;
  c.n = n;
  c.sm = sm;
  c.title = pg.title;
  c.chr = 0.7;
  c.line_width = plot_line_width(&pg);
  c.key = sm->rank[0] >= 0 && sm->rank[0] < d ? sm->rank[0] : 0;
  const char *unit = range_unit(&dist[c.key].range);
  if (!unit) unit = "?";
  c.xscale = axis_unit(unit, &unit);
  snprintf(c.xtitle, sizeof c.xtitle, "%s [%s] (SRC %+.2f)", dist[c.key].range.key, unit,
           sm->src_error[c.key]);
  snprintf(c.counts, sizeof c.counts, "%zu samples: %zu at rest, %zu within ±%.3g mm (%.1f %%), "
           "%zu not at rest, %zu failed", n, sm->at_rest, sm->within, 1e3 * sm->accuracy,
           100.0 * sm->fraction_within, sm->moving, sm->failed);
  c.xs = malloc(n * sizeof *c.xs);
  c.ys = malloc(n * sizeof *c.ys);
  if (!c.xs || !c.ys)
    st = pneu_error_set(err, PNEU_ENOMEM, "write plot %s: out of memory", path);
  else
    st = plot_render(path, &pg, draw_robust, &c, err);
  free(c.xs);
  free(c.ys);
  return st;
}

/* ---- the cycle time against the on/off valves' switching delay (pneu_plot_delays) ---------- */

typedef struct delay_fig {
  const pneu_delay_point *pts;
  int n, nschemes;
  const char *title;
  double x0, x1, y0, y1;
  double chr, line_width;
} delay_fig;

static const char *const delay_labels[PNEU_DELAY_SCHEMES] = {
    "ABCDE, on/off Р2 (solenoid, delayed)", "ABCDE, Р2 moved by the stepper",
    "AFE, one switch (stepper Р2)", "multi-switch bang-bang (stepper Р2)"};
static const char *const delay_glyphs[PNEU_DELAY_SCHEMES] = {"●", "■", "▲", "◆"};

static void draw_delays(const void *ctx) {
  const delay_fig *f = ctx;
  pladv(0);
  plschr(0.0, f->chr);
  plvpor(0.1, 0.95, 0.12, f->title ? 0.88 : 0.93);
  plwind(f->x0, f->x1, f->y0, f->y1);
  labels_frame();
  plcol0(C_GRID);
  plbox("g", 0.0, 0, "g", 0.0, 0);
  plcol0(C_FG);
  plbox("bcnst", 0.0, 0, "bcnstv", 0.0, 0);
  label_mtex("b", 3.0, 0.5, 0.5, "switching delay of the on/off valves, control.valve.delay [ms]");
  label_mtex("l", 5.0, 0.5, 0.5, "cycle time at rest, positioned [s]");
  if (f->title) {
    plschr(0.0, 1.15 * f->chr);
    label_mtex("t", 1.5, 0.5, 0.5, f->title);
    plschr(0.0, f->chr);
  }
  plot_legend l;
  memset(&l, 0, sizeof l);
  for (int s = 0; s < f->nschemes; ++s) {
    const int color = C_CURVE + s;
    plcol0(color);
    plwidth(f->line_width);
    pllsty(s == PNEU_DELAY_ABCDE_STEPPER ? 2 : 1);
    PLFLT x[PNEU_DELAY_MAX], y[PNEU_DELAY_MAX];
    PLINT m = 0;
    for (int k = 0; k <= f->n; ++k) { /* a run of feasible points is one line */
      const int ok = k < f->n && f->pts[k].feasible[s];
      if (ok) {
        x[m] = 1e3 * f->pts[k].delay;
        y[m++] = f->pts[k].t[s];
        continue;
      }
      if (m > 1) plline(m, x, y);
      if (m > 0) plot_glyphs(m, x, y, delay_glyphs[s], color, 0.6, f->chr);
      plcol0(color);
      m = 0;
    }
    pllsty(1);
    plwidth(1.0);
    plot_legend_add(&l, delay_labels[s], color, s == PNEU_DELAY_ABCDE_STEPPER ? 2 : 1,
               f->line_width, delay_glyphs[s], -1);
  }
  PLFLT w, h;
  pllegend(&w, &h, PL_LEGEND_BACKGROUND | PL_LEGEND_BOUNDING_BOX,
           PL_POSITION_TOP | PL_POSITION_LEFT | PL_POSITION_INSIDE | PL_POSITION_VIEWPORT, 0.02,
           0.02, 0.08, C_BG, C_GRID, 1, 0, 0, l.n, l.opt, 0.8, 0.85 * f->chr, 2.0, 0.0,
           l.text_colors, l.text, NULL, NULL, NULL, NULL, l.line_colors, l.line_styles,
           l.line_widths, l.symbol_colors, l.symbol_scales, l.symbol_numbers, l.symbols);
  /* its box, inside the frame at its top left (w, h: fractions of the viewport) */
  PLFLT vx0, vx1, vy0, vy1;
  plgvpd(&vx0, &vx1, &vy0, &vy1);
  const double lx0 = vx0 + 0.02 * (vx1 - vx0), ly1 = vy1 - 0.02 * (vy1 - vy0);
  labels_add(PLOT_BOX_LEGEND, labels_current_frame(), lx0, ly1 - h * (vy1 - vy0),
             lx0 + w * (vx1 - vx0), ly1, "legend");
}

pneu_status pneu_plot_delays(const pneu_delay_point *pts, int n, int multi, const char *path,
                             const pneu_plot_options *opt, pneu_error *err) {
  if (!pts || !path || !*path)
    return pneu_error_set(err, PNEU_EINVAL, "write delay plot: no points or no path");
  if (n < 1 || n > PNEU_DELAY_MAX)
    return pneu_error_set(err, PNEU_EINVAL, "cannot write plot %s: %d delays, expected 1 to %d",
                          path, n, PNEU_DELAY_MAX);
  plot_page pg;
  pneu_status st = plot_page_of(path, opt, &pg, err);
  if (st != PNEU_OK) return st;
  delay_fig f;
  memset(&f, 0, sizeof f);
  f.pts = pts;
  f.n = n;
  f.nschemes = multi ? PNEU_DELAY_SCHEMES : PNEU_DELAY_MULTI;
  f.title = pg.title;
  f.chr = 0.8;
  f.line_width = plot_line_width(&pg);
  double lo = INFINITY, hi = -INFINITY, d0 = INFINITY, d1 = -INFINITY;
  for (int k = 0; k < n; ++k) {
    d0 = fmin(d0, 1e3 * pts[k].delay);
    d1 = fmax(d1, 1e3 * pts[k].delay);
    for (int s = 0; s < f.nschemes; ++s)
      if (pts[k].feasible[s] && isfinite(pts[k].t[s])) {
        lo = fmin(lo, pts[k].t[s]);
        hi = fmax(hi, pts[k].t[s]);
      }
  }
  if (!(hi >= lo))
    return pneu_error_set(err, PNEU_EINVAL, "cannot write plot %s: no scheme is feasible at any "
                          "delay", path);
  const double span = fmax(hi - lo, 1e-3), dspan = fmax(d1 - d0, 1.0);
  f.x0 = d0 - 0.03 * dspan;
  f.x1 = d1 + 0.03 * dspan;
  f.y0 = lo - 0.08 * span;
  f.y1 = hi + 0.45 * span; /* room for the legend above the curves */
  return plot_render(path, &pg, draw_delays, &f, err);
}
