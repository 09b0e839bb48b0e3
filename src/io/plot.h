/*
 * The layout of the Fig. 6 figure (src/io/plot.c) as pneu_plot_write draws it: its panels,
 * each panel's curves (trace columns), how many it drew and its legend rows. Internal: for the
 * tests, which assert that every column of a panel's kind is drawn (a line's cells too) and
 * what the legend says about it.
 */
#ifndef PNEU_IO_PLOT_H
#define PNEU_IO_PLOT_H

#include "pneudrive/output.h"
#include "pneudrive/trace.h"

#define PNEU_PLOT_PANELS 4      /* Fig. 6's panels (motion, pressure, temperature, spool) */
/* Most rows a panel's legend has: nine rows fit beside a panel of the four (they overhang it a
 * little, into the gap beside the neighbours' shorter legends). If a panel has more, the last
 * row says how many curves are drawn but not listed ("+ 17 not listed"). */
#define PNEU_PLOT_LEGEND_ROWS 9
#define PNEU_PLOT_LEGEND_TEXT 80

typedef struct pneu_plot_panel_layout {
  int kind;                /* pneu_panel */
  int ncurves;             /* curves: every column of the panel's kind */
  int drawn;               /* curves drawn on the page (the ones with data) */
  int col[PNEU_COL_MAX];   /* their trace columns, in column order */
  int family[PNEU_COL_MAX]; /* the family (a line's cells) a curve belongs to; -1: none */
  int nfamilies;
  int nlegend; /* legend rows (a family has two: its near end and its far end) */
  char legend[PNEU_PLOT_LEGEND_ROWS][PNEU_PLOT_LEGEND_TEXT];
  char axis[64];  /* the left axis's title, its unit in it ("pressure [bar, gauge]") */
  double lo, hi;  /* the left axis's curves' values as plotted (the first trace), min and max */
} pneu_plot_panel_layout;

typedef struct pneu_plot_layout {
  int npanels;
  pneu_plot_panel_layout panel[PNEU_PLOT_PANELS];
} pneu_plot_layout;

/* pneu_plot_write (include/pneudrive/output.h), and the layout it drew into *layout (if not
 * NULL; zeroed on failure). */
pneu_status pneu_plot_write_layout(const pneu_trace *tr, const pneu_report *rep, const char *path,
                                   const pneu_plot_options *opt, pneu_plot_layout *layout,
                                   pneu_error *err);

#endif
