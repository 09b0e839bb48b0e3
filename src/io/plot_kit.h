/*
 * The drawing kit of the figures (src/io/plot.c), shared with the charts of the parameter
 * studies that the fitting layer draws (src/fit/study_plot.c): the palette's colour indices,
 * a page and its renderer (plot_render owns the files and PLplot's global state; a chart only
 * draws), a legend built entry by entry, glyphs, filled rectangles and axis ranges. Internal to
 * the upper layer (PLplot types); the io layer knows no type of the fitting layer, the studies'
 * charts come to it through plot_render.
 */
#ifndef PNEU_IO_PLOT_KIT_H
#define PNEU_IO_PLOT_KIT_H

#include <plplot.h>

#include "pneudrive/output.h"
#include "pneudrive/status.h"

/* cmap0 indices of the palette (plot.c's palette[]) */
enum {
  C_BG = 0, C_FG = 1, C_GRID = 2, C_STAGE = 3, C_CURVE = 4,
  /* the studies' charts */
  C_FAILED = 12, C_MOVING = 13, C_BAND = 14, C_NOREST_COL = 15, C_BEST = 16
};

/* A plot's page: the format from the file name, the size from the options. */
typedef struct plot_page {
  pneu_plot_format fmt;
  int w, h;            /* pixels (PNG, SVG) or points (PDF) */
  const char *title;   /* may be NULL; points to title_text */
  char title_text[1100];
  int background_only; /* draw nothing but the page */
  const char *labels;  /* where the text's boxes go (NULL: nowhere) */
  int units, gauge;    /* Fig. 6's axes (pneu_plot_options) */
  double p_atm;
} plot_page;

/* A figure's drawing: called between plinit() and plend1() on a private stream of the page's
 * size, with the palette as cmap0. It must hold no resources of its own while it calls PLplot:
 * a PLplot fatal error longjmp()s out of it. */
typedef void (*plot_draw_fn)(const void *ctx);

/* A legend built entry by entry. */
enum { LEGEND_MAX = 8 };
typedef struct plot_legend {
  int n;
  PLINT opt[LEGEND_MAX], text_colors[LEGEND_MAX], box_colors[LEGEND_MAX],
      box_patterns[LEGEND_MAX], line_colors[LEGEND_MAX], line_styles[LEGEND_MAX],
      symbol_colors[LEGEND_MAX], symbol_numbers[LEGEND_MAX];
  PLFLT box_scales[LEGEND_MAX], box_line_widths[LEGEND_MAX], line_widths[LEGEND_MAX],
      symbol_scales[LEGEND_MAX];
  const char *text[LEGEND_MAX], *symbols[LEGEND_MAX];
} plot_legend;

/* Check the path's extension and the size; fill pg. */
pneu_status plot_page_of(const char *path, const pneu_plot_options *opt, plot_page *pg,
                         pneu_error *err);

/* Data line width for a page (scaled to a 1600x1200 page). */
double plot_line_width(const plot_page *pg);

/* Open a private PLplot stream on a temporary file next to path, draw, close it, check that the
 * file is complete and rename it over path (atomically; in an output transaction kept for the
 * commit). A failure leaves no file and path as it was. Not thread-safe (PLplot). */
pneu_status plot_render(const char *path, const plot_page *pg, plot_draw_fn draw_fn,
                        const void *ctx, pneu_error *err);

/* An axis range [lo, hi] around the data range [a, b], widened by `margin` of the span each
 * side, or by 10 % of the value if the data are flat; 0 (lo, hi untouched) if there are no data
 * (a > b). */
int plot_pad_range(double a, double b, double margin, double *lo, double *hi);

/* A filled rectangle in world coordinates, in the current colour. */
void plot_fill_rect(double x0, double y0, double x1, double y1);

/* A legend entry: a line (style > 0), a symbol (not NULL) and/or a filled box (box_color >= 0). */
void plot_legend_add(plot_legend *l, const char *text, int color, int style, double width,
                     const char *symbol, int box_color);

/* The legend to the right of the viewport, `gap` beyond it (normalised viewport units),
 * centred vertically; its box is recorded for the layout check (pneu_plot_options.labels). */
void plot_legend_draw(const plot_legend *l, double chr, double gap);

/* Glyphs at n points, in color, at scale x the character height chr. */
void plot_glyphs(PLINT n, const PLFLT *x, const PLFLT *y, const char *glyph, int color,
                 double scale, double chr);

#endif
