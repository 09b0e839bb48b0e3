/*
 * The text of a figure as boxes on the page (src/io/plot_labels.c): every label the figures of
 * src/io/plot.c draw goes through these functions, which draw it with PLplot and record its box,
 * so that a label can be placed where no other one is (label_place) and a test can check a
 * figure's layout (the boxes written by labels_write, pneu_plot_options.labels).
 *
 * Boxes are in page fractions, x to the right and y up, [0, 1] each. A text's box is estimated
 * from DejaVu Sans' advance widths (the font the cairo devices and the svg device draw with)
 * and PLplot's character height (the capital letters' height; the font's em is 1.34 of it, as
 * PLplot's svg driver sets it): ascenders, descenders and brackets included. Tick labels are
 * PLplot's own (plbox) and are not recorded: the frames are, and a label outside a frame must
 * not cross it.
 *
 * Kinds: a frame (a panel's plot area, the viewport), a label inside a frame (it must stay in
 * it), a label outside every frame (a title, an axis title, a panel's tag) and a legend (its
 * whole box, outside the frames or inside its own). Not thread-safe (PLplot is not either):
 * one figure is recorded at a time, between labels_reset and labels_write.
 */
#ifndef PNEU_IO_PLOT_LABELS_H
#define PNEU_IO_PLOT_LABELS_H

#include "pneudrive/status.h"

typedef enum plot_box_kind {
  PLOT_BOX_FRAME = 0, /* a plot area */
  PLOT_BOX_IN = 1,    /* a label inside frame `frame` */
  PLOT_BOX_OUT = 2,   /* a label outside the frames */
  PLOT_BOX_LEGEND = 3 /* a legend: outside the frames, or inside frame `frame` if >= 0 */
} plot_box_kind;

#define PLOT_MAX_BOXES 1024
#define PLOT_BOX_TEXT 160

typedef struct plot_box {
  int kind;  /* plot_box_kind */
  int frame; /* the frame a label or legend lies inside; -1: none */
  double x0, y0, x1, y1;
  char text[PLOT_BOX_TEXT];
} plot_box;

/* Forget the boxes recorded (before a figure is drawn). */
void labels_reset(void);

/* Record the current viewport as a frame; its index. */
int labels_frame(void);

/* The current frame (the last recorded), -1 if none. */
int labels_current_frame(void);

/* The size of text at the current character height, in page fractions along and across the
 * text (w: its advance, h: descender to ascender). */
void labels_text_size(const char *text, double *w, double *h);

/* A label at world point (x, y) like plptex(x, y, dx, dy, just, text), inside the current
 * frame, recorded. */
void label_ptex(double x, double y, double dx, double dy, double just, const char *text);

/* The same, recorded as `kind` (PLOT_BOX_IN: inside the current frame; else outside every
 * frame, e.g. text in a viewport that is no frame). */
void label_text(int kind, double x, double y, double dx, double dy, double just,
                const char *text);

/* A label beside the current viewport like plmtex(side, disp, pos, just, text), for side
 * "t", "b", "l" or "r" (parallel to the edge), recorded as outside the frames. */
void label_mtex(const char *side, double disp, double pos, double just, const char *text);

/* The page box of horizontal text centred (just 0.5) or left-aligned (just 0) at world point
 * (x, y): what label_ptex(x, y, 1, 0, just, text) would record. */
void labels_box_at(double x, double y, double just, const char *text, plot_box *b);

/* 1 if box b overlaps no recorded label or legend box and, if frame >= 0, lies inside that
 * frame; a label's box may touch another (shared edges are not overlaps). */
int labels_free(const plot_box *b, int frame);

/* Record a box (a legend's, one placed by hand). */
void labels_add(int kind, int frame, double x0, double y0, double x1, double y1,
                const char *text);

/* World coordinates of the current window to page fractions and back. */
void labels_world_to_page(double x, double y, double *px, double *py);
void labels_page_to_world(double px, double py, double *x, double *y);

/* The boxes recorded so far (n of them). */
const plot_box *labels_boxes(int *n);

/* Write the boxes to path (if not NULL), one a line:
 *   KIND<TAB>FRAME<TAB>X0<TAB>Y0<TAB>X1<TAB>Y1<TAB>TEXT
 * KIND frame, in, out or legend; a first line "# pneudrive plot labels: page W H" gives the
 * page's size in its units (pixels or points). Written atomically. */
pneu_status labels_write(const char *path, int page_w, int page_h, pneu_error *err);

#endif
