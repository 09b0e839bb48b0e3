/*
 * The cycle as a figure like the article's Fig. 6 (pneu_plot_write, include/pneudrive/output.h),
 * drawn with PLplot's cairo devices (pngcairo, svgcairo, pdfcairo).
 *
 * Layout: four panels stacked on one time axis, (a) position and speed, (b) pressures P1-P5,
 * (c) temperatures T1, T2, (d) spool displacements and braking force; panels with two
 * quantities use a left and a right axis. The stages of the five-stage report are dashed
 * vertical lines named on every panel; each panel has a legend to its right.
 *
 * Files: PLplot writes the file itself, by name. It is given a temporary file next to the
 * target (plsfnam) and the finished file is renamed over the target (src/io/outfile.h).
 *
 * PLplot's error paths print and exit: plexit() calls the user exit handler, then prints and
 * calls exit(). The library must never exit, so the handler records the message and longjmp()s
 * back here (PLplot's documented way out is a handler that does not return); plabort()
 * messages (non-fatal) are recorded through the abort handler and turned into a failure.
 * Errors are avoided up front: the device is looked up with plgDevs (an unknown device would
 * make plinit ask on stdin), the file is created before PLplot opens it, data are checked
 * finite. PLplot keeps global state: this is not thread-safe. A private stream (plmkstrm) is
 * used so that a caller's own PLplot stream is left alone.
 */
#include <ctype.h>
#include <math.h>
#include <plplot.h>
#include <setjmp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "io/outfile.h"
#include "pneudrive/output.h"

/* ---- PLplot error hooks ------------------------------------------------------------------ */

static jmp_buf plot_escape;
static int plot_armed;
static char plot_message[256];

static void keep_message(const char *m) {
  if (plot_message[0] || !m) return;
  snprintf(plot_message, sizeof plot_message, "%s", m);
  for (char *c = plot_message; *c; ++c)
    if ((unsigned char)*c < 0x20) *c = ' ';
}

static int plot_on_exit(PLCHAR_VECTOR message) {
  keep_message(message && *message ? message : "PLplot fatal error");
  if (plot_armed) {
    plot_armed = 0;
    longjmp(plot_escape, 1);
  }
  return 1; /* not inside pneu_plot_write: let PLplot exit as it would anyway */
}

static void plot_on_abort(PLCHAR_VECTOR message) { keep_message(message); }

/* ---- formats ------------------------------------------------------------------------------ */

static const char *const devices[] = {"pngcairo", "svgcairo", "pdfcairo"};

pneu_plot_format pneu_plot_format_of(const char *path) {
  if (!path) return PNEU_PLOT_NONE;
  const char *slash = strrchr(path, '/'), *dot = strrchr(path, '.');
  if (!dot || (slash && dot < slash) || dot == path || (slash && dot == slash + 1))
    return PNEU_PLOT_NONE;
  char ext[8] = {0};
  size_t n = strlen(dot + 1);
  if (n >= sizeof ext) return PNEU_PLOT_NONE;
  for (size_t i = 0; i < n && i + 1 < sizeof ext; ++i)
    ext[i] = (char)tolower((unsigned char)dot[1 + i]);
  if (strcmp(ext, "png") == 0) return PNEU_PLOT_PNG;
  if (strcmp(ext, "svg") == 0) return PNEU_PLOT_SVG;
  if (strcmp(ext, "pdf") == 0) return PNEU_PLOT_PDF;
  return PNEU_PLOT_NONE;
}

void pneu_plot_default_options(pneu_plot_options *opt) {
  if (!opt) return;
  memset(opt, 0, sizeof *opt);
}

static int device_available(const char *name) {
  const char *menu[128] = {0}, *dev[128] = {0};
  const char **pm = menu, **pd = dev;
  int n = 128;
  plgDevs(&pm, &pd, &n);
  for (int i = 0; i < n && i < 128; ++i)
    if (dev[i] && strcmp(dev[i], name) == 0) return 1;
  return 0;
}

/* ---- drawing ------------------------------------------------------------------------------ */

enum { C_BG = 0, C_FG = 1, C_GRID = 2, C_STAGE = 3, C_CURVE = 4 };

static const int palette[][3] = {
    {255, 255, 255}, {0, 0, 0},      {222, 222, 222}, {90, 90, 90}, /* bg fg grid stage */
    {31, 119, 180},  {214, 39, 40},  {44, 160, 44},   {255, 127, 14},  /* curves */
    {148, 103, 189}, {140, 86, 75},  {23, 190, 207},  {188, 189, 34},
};
#define NCOLORS ((int)(sizeof palette / sizeof palette[0]))

typedef struct curve {
  int col;           /* trace column */
  double scale;      /* plotted value = scale * column */
  const char *label; /* legend text */
  int color;         /* cmap0 index */
  int style;         /* line style 1 solid, 2.. dashed */
  int right;         /* 1: right axis */
} curve;

typedef struct panel {
  const char *tag, *left, *right; /* "(a)", left and right axis labels (right may be NULL) */
  curve c[6];
  int n;
} panel;

static const panel panels[4] = {
    {"(a)", "position x [mm]", "speed v [m/s]",
     {{PNEU_COL_X, 1e3, "x position (left)", C_CURVE + 0, 1, 0},
      {PNEU_COL_V, 1.0, "v speed (right)", C_CURVE + 1, 1, 1}},
     2},
    {"(b)", "pressure [bar, absolute]", NULL,
     {{PNEU_COL_P1, 1e-5, "P₁ chamber 1", C_CURVE + 0, 1, 0},
      {PNEU_COL_P2, 1e-5, "P₂ chamber 2", C_CURVE + 1, 1, 0},
      {PNEU_COL_P3, 1e-5, "P₃ nozzle 1", C_CURVE + 2, 1, 0},
      {PNEU_COL_P4, 1e-5, "P₄ nozzle 2", C_CURVE + 3, 1, 0},
      {PNEU_COL_P5, 1e-5, "P₅ brake", C_CURVE + 4, 1, 0}},
     5},
    {"(c)", "temperature [K]", NULL,
     {{PNEU_COL_T1, 1.0, "T₁ chamber 1", C_CURVE + 0, 1, 0},
      {PNEU_COL_T2, 1.0, "T₂ chamber 2", C_CURVE + 1, 1, 0}},
     2},
    {"(d)", "spool displacement [mm]", "braking force [N]",
     {{PNEU_COL_XS1, 1e3, "spool 1 (left)", C_CURVE + 0, 1, 0},
      {PNEU_COL_XS2, 1e3, "spool 2 (left)", C_CURVE + 2, 1, 0},
      {PNEU_COL_XS3, 1e3, "spool 3 (left)", C_CURVE + 3, 1, 0},
      {PNEU_COL_XS4, 1e3, "spool 4 (left)", C_CURVE + 4, 1, 0},
      {PNEU_COL_FBRAKE, 1.0, "F brake (right)", C_CURVE + 1, 1, 1}},
     5},
};

typedef struct figure {
  const pneu_trace *tr;
  const pneu_report *rep;
  const char *title;
  double t0, t1;     /* time axis */
  double *xs, *ys;   /* scratch of tr->rows points */
  double chr;        /* character scale */
  double line_width; /* data line width */
} figure;

static int column_has_data(const pneu_trace *tr, int c) {
  for (size_t i = 0; i < tr->rows; ++i)
    if (isfinite(pneu_trace_row(tr, i)[c])) return 1;
  return 0;
}

/* Range of the panel's curves on one side; 0 if none has data. */
static int side_range(const figure *fg, const panel *p, int right, double *lo, double *hi) {
  double a = INFINITY, b = -INFINITY;
  for (int k = 0; k < p->n; ++k) {
    if (p->c[k].right != right) continue;
    for (size_t i = 0; i < fg->tr->rows; ++i) {
      double v = p->c[k].scale * pneu_trace_row(fg->tr, i)[p->c[k].col];
      if (!isfinite(v)) continue;
      if (v < a) a = v;
      if (v > b) b = v;
    }
  }
  if (!(a <= b)) return 0;
  double span = b - a, mag = fmax(fabs(a), fabs(b));
  if (span <= 1e-9 * fmax(mag, 1e-300)) { /* flat: a band around the value */
    double h = mag > 0 ? 0.1 * mag : 1.0;
    a -= h;
    b += h;
  } else {
    a -= 0.05 * span;
    b += 0.05 * span;
  }
  *lo = a;
  *hi = b;
  return 1;
}

/* Draw one curve, skipping non-finite points (each finite run is one polyline). */
static void draw_curve(const figure *fg, const curve *c) {
  size_t n = 0;
  plcol0(c->color);
  pllsty(c->style);
  plwidth(fg->line_width);
  for (size_t i = 0; i <= fg->tr->rows; ++i) {
    double t = i < fg->tr->rows ? pneu_trace_row(fg->tr, i)[PNEU_COL_TIME] : NAN;
    double v = i < fg->tr->rows ? c->scale * pneu_trace_row(fg->tr, i)[c->col] : NAN;
    if (isfinite(t) && isfinite(v)) {
      fg->xs[n] = t;
      fg->ys[n] = v;
      ++n;
      continue;
    }
    if (n > 1) plline((PLINT)n, fg->xs, fg->ys);
    n = 0;
  }
  pllsty(1);
  plwidth(1.0);
}

/* Stage boundaries as dashed lines and names, in the current window [t0, t1] × [lo, hi]. */
static void draw_stages(const figure *fg, double lo, double hi) {
  if (!fg->rep) return;
  double dx = 0.006 * (fg->t1 - fg->t0), ytop = hi - 0.03 * (hi - lo);
  double last_end = NAN;
  plschr(0.0, 0.8 * fg->chr);
  for (int s = 0; s < PNEU_STAGE_COUNT; ++s) {
    const pneu_stage_report *st = &fg->rep->stage[s];
    if (!st->present) continue;
    if (st->t_start > fg->t0) {
      plcol0(C_STAGE);
      pllsty(2);
      pljoin(st->t_start, lo, st->t_start, hi);
      pllsty(1);
    }
    plcol0(C_STAGE);
    plptex(st->t_start + dx, ytop, 0.0, 1.0, 1.0, pneu_stage_name(s));
    last_end = st->t_end;
  }
  if (isfinite(last_end) && fg->rep->stopped && last_end < fg->t1) {
    plcol0(C_STAGE);
    pllsty(2);
    pljoin(last_end, lo, last_end, hi);
    pllsty(1);
    plcol0(C_STAGE);
    plptex(last_end + dx, ytop, 0.0, 1.0, 1.0, "stop");
  }
  plschr(0.0, fg->chr);
}

static void draw_legend(const figure *fg, const panel *p, const int *shown) {
  PLINT opt[6], text_colors[6], line_colors[6], line_styles[6];
  PLFLT line_widths[6];
  const char *text[6];
  int n = 0;
  for (int k = 0; k < p->n; ++k) {
    if (!shown[k]) continue;
    opt[n] = PL_LEGEND_LINE;
    text_colors[n] = C_FG;
    line_colors[n] = p->c[k].color;
    line_styles[n] = p->c[k].style;
    line_widths[n] = fg->line_width;
    text[n] = p->c[k].label;
    ++n;
  }
  if (n == 0) return;
  PLFLT w, h;
  /* pllegend's text_scale is relative to the default character height, not the current one */
  /* no box: PLplot sizes it with Hershey metrics, narrower than the cairo fonts drawn */
  pllegend(&w, &h, 0,
           PL_POSITION_RIGHT | PL_POSITION_OUTSIDE | PL_POSITION_VIEWPORT, 0.115, 0.0, 0.05,
           C_BG, C_FG, 1, 0, 0, n, opt, 0.8, 0.85 * fg->chr, 1.8, 0.0,
           text_colors, text, NULL, NULL, NULL, NULL, line_colors, line_styles, line_widths,
           NULL, NULL, NULL, NULL);
}

static void draw_panel(const figure *fg, const panel *p, int index, double ybot, double ytop) {
  int shown[6] = {0}, any_left = 0, any_right = 0;
  for (int k = 0; k < p->n; ++k) {
    shown[k] = column_has_data(fg->tr, p->c[k].col);
    if (shown[k]) *(p->c[k].right ? &any_right : &any_left) = 1;
  }
  const int bottom = index == 3;
  double lo = -1, hi = 1, rlo = -1, rhi = 1;
  if (any_left) side_range(fg, p, 0, &lo, &hi);
  if (any_right) side_range(fg, p, 1, &rlo, &rhi);
  const int two_axes = p->right != NULL;

  plvpor(0.08, 0.75, ybot, ytop);
  plwind(fg->t0, fg->t1, lo, hi);
  plcol0(C_GRID);
  plbox("g", 0.0, 0, "g", 0.0, 0);
  plcol0(C_FG);
  plbox(bottom ? "bcnst" : "bcst", 0.0, 0, two_axes ? "bnstv" : "bcnstv", 0.0, 0);
  plschr(0.0, 0.85 * fg->chr);
  plmtex("l", 5.2, 0.5, 0.5, p->left);
  plschr(0.0, fg->chr);
  if (bottom) plmtex("b", 2.6, 0.5, 0.5, "time t [s]");
  plmtex("t", 0.5, 0.0, 0.0, p->tag);
  if (index == 0 && fg->title) {
    plschr(0.0, 1.15 * fg->chr);
    plmtex("t", 1.0, 0.5, 0.5, fg->title);
    plschr(0.0, fg->chr);
  }
  draw_stages(fg, lo, hi);
  for (int k = 0; k < p->n; ++k)
    if (shown[k] && !p->c[k].right) draw_curve(fg, &p->c[k]);
  if (two_axes) {
    plwind(fg->t0, fg->t1, rlo, rhi);
    plcol0(C_FG);
    plbox("", 0.0, 0, "cmstv", 0.0, 0);
    plschr(0.0, 0.85 * fg->chr);
    plmtex("r", 5.2, 0.5, 0.5, p->right);
    plschr(0.0, fg->chr);
    for (int k = 0; k < p->n; ++k)
      if (shown[k] && p->c[k].right) draw_curve(fg, &p->c[k]);
  }
  draw_legend(fg, p, shown);
}

static void draw(const figure *fg) {
  pladv(0);
  plschr(0.0, fg->chr);
  const double top = fg->title ? 0.945 : 0.975, bottom = 0.065, gap = 0.018;
  const double h = (top - bottom - 3 * gap) / 4;
  for (int i = 0; i < 4; ++i) {
    double ytop = top - i * (h + gap);
    draw_panel(fg, &panels[i], i, ytop - h, ytop);
  }
}

/* ---- the writer --------------------------------------------------------------------------- */

/* cairo does not report write errors (a full disk gives a truncated file), so the finished file
 * is checked for its format's trailer: PNG IEND chunk, PDF %%EOF, SVG </svg>. 1 if complete. */
static int file_complete(const char *path, pneu_plot_format fmt) {
  FILE *f = fopen(path, "rb");
  if (!f) return 0;
  unsigned char tail[64];
  size_t n = 0;
  if (fseek(f, -(long)sizeof tail, SEEK_END) != 0) rewind(f);
  n = fread(tail, 1, sizeof tail, f);
  fclose(f);
  static const unsigned char iend[12] = {0, 0, 0, 0, 'I', 'E', 'N', 'D', 0xAE, 0x42, 0x60, 0x82};
  const char *mark = fmt == PNEU_PLOT_PDF ? "%%EOF" : "</svg>";
  if (fmt == PNEU_PLOT_PNG)
    return n >= sizeof iend && memcmp(tail + n - sizeof iend, iend, sizeof iend) == 0;
  size_t m = strlen(mark);
  for (size_t i = 0; i + m <= n; ++i)
    if (memcmp(tail + i, mark, m) == 0) return 1;
  return 0;
}

pneu_status pneu_plot_write(const pneu_trace *tr, const pneu_report *rep, const char *path,
                            const pneu_plot_options *opt, pneu_error *err) {
  if (!tr || !path || !*path)
    return pneu_error_set(err, PNEU_EINVAL, "write plot: no trace or no output path");
  pneu_plot_format fmt = pneu_plot_format_of(path);
  if (fmt == PNEU_PLOT_NONE)
    return pneu_error_set(err, PNEU_EINVAL,
                          "cannot write plot %s: unknown format; the name must end in .png, "
                          ".svg or .pdf",
                          path);
  if (tr->rows < 2 || !tr->data)
    return pneu_error_set(err, PNEU_EINVAL, "cannot write plot %s: the trace has %zu rows, need 2",
                          path, tr->rows);
  pneu_plot_options o;
  pneu_plot_default_options(&o);
  if (opt) o = *opt;
  int w = o.width > 0 ? o.width : fmt == PNEU_PLOT_PDF ? 842 : 1600;
  int h = o.height > 0 ? o.height : fmt == PNEU_PLOT_PDF ? 595 : 1200;
  if (w < 200 || h < 150 || w > 20000 || h > 20000)
    return pneu_error_set(err, PNEU_EINVAL,
                          "cannot write plot %s: size %dx%d is outside 200x150 to 20000x20000",
                          path, w, h);

  pneu_report own;
  if (!rep) {
    pneu_status st = pneu_report_analyse(tr, NULL, &own, err);
    if (st != PNEU_OK) return st;
    rep = &own;
  }
  double t0 = pneu_trace_row(tr, 0)[PNEU_COL_TIME];
  double t1 = pneu_trace_row(tr, tr->rows - 1)[PNEU_COL_TIME];
  if (!isfinite(t0) || !isfinite(t1) || !(t1 > t0))
    return pneu_error_set(err, PNEU_EINVAL,
                          "cannot write plot %s: time runs from %g to %g s; need an interval", path,
                          t0, t1);

  if (!device_available(devices[fmt]))
    return pneu_error_set(err, PNEU_EIO,
                          "cannot write plot %s: PLplot device %s is not available (install "
                          "plplot-driver-cairo)",
                          path, devices[fmt]);

  figure fg = {tr, rep, o.title, t0, t1, NULL, NULL, 0, 0};
  fg.xs = malloc(tr->rows * sizeof *fg.xs);
  fg.ys = malloc(tr->rows * sizeof *fg.ys);
  if (!fg.xs || !fg.ys) {
    free(fg.xs);
    free(fg.ys);
    return pneu_error_set(err, PNEU_ENOMEM, "write plot %s: out of memory", path);
  }
  /* PLplot's default character height already follows the page size, so one scale suits every
   * size; lines are absolute (cairo: 72 units per inch) and are scaled to a 1600x1200 page. */
  double diag = sqrt((double)w * w + (double)h * h) / 2000.0;
  fg.chr = 0.7;
  fg.line_width = fmax(0.8, 2.0 * diag);

  pneu_tmpfile t;
  pneu_status st = pneu_tmp_create(&t, path, "plot", NULL, err);
  if (st != PNEU_OK) {
    free(fg.xs);
    free(fg.ys);
    return st;
  }
  /* PLplot's handlers are global: ours are installed for this call only (NULL restores
   * PLplot's defaults for the caller's own use of PLplot). */
  plot_message[0] = '\0';
  plsexit(plot_on_exit);
  plsabort(plot_on_abort);
  PLINT old_stream = 0, stream = -1;
  plgstrm(&old_stream);
  plmkstrm(&stream);
  if (stream < 0) {
    plsexit(NULL);
    plsabort(NULL);
    pneu_tmp_abort(&t);
    free(fg.xs);
    free(fg.ys);
    return pneu_error_set(err, PNEU_EIO, "cannot write plot %s: no free PLplot stream", path);
  }
  plsdev(devices[fmt]);
  plsfnam(t.tmp);
  plspage(0.0, 0.0, w, h, 0, 0);
  plscmap0n(NCOLORS);
  for (int i = 0; i < NCOLORS; ++i) plscol0(i, palette[i][0], palette[i][1], palette[i][2]);

  if (setjmp(plot_escape) == 0) {
    plot_armed = 1;
    plinit();
    if (o.background_only)
      pladv(0);
    else
      draw(&fg);
    plend1();
    plot_armed = 0;
  } else {
    /* PLplot called plexit(): the stream is abandoned, not ended (ending it could exit) */
    plot_armed = 0;
  }
  plsstrm(old_stream);
  plsexit(NULL);
  plsabort(NULL);
  free(fg.xs);
  free(fg.ys);

  if (plot_message[0] || !file_complete(t.tmp, fmt)) {
    st = pneu_error_set(err, PNEU_EIO, "cannot write plot %s: %s", path,
                        plot_message[0] ? plot_message
                                        : "the file PLplot wrote is incomplete (disk full?)");
    pneu_tmp_abort(&t);
    return st;
  }
  st = pneu_tmp_commit(&t, "plot", err);
  if (st == PNEU_OK) pneu_error_clear(err);
  return st;
}
