/*
 * A figure's labels as boxes on the page: drawn with PLplot and recorded (src/io/plot_labels.h).
 *
 * The text extent: PLplot's character height (plgchr, millimetres) is the height of the
 * capital letters; the font's em is 1.34 of it (the ratio PLplot's svg driver writes as
 * font-size; the cairo devices draw the same size: measured on a 1600x1200 PNG, "HHHHHHHHHH"
 * at 6.91 mm is 195 px wide and 20 px high, 0.71 em and 0.73 em of DejaVu Sans). PLplot puts
 * the reference point of a text at the middle of the capitals, so the box spans from the
 * descenders (0.82 of the character height below it) to the ascenders and brackets (0.55
 * above). Widths are DejaVu Sans' advances in em; a character outside ASCII (a subscript, a
 * Greek letter, a symbol) counts 0.84 em, the widest of its kind used here.
 */
#define _POSIX_C_SOURCE 200809L

#include <math.h>
#include <plplot.h>
#include <stdio.h>
#include <string.h>

#include "io/plot_labels.h"
#include "pneudrive/output.h"

static plot_box boxes[PLOT_MAX_BOXES];
static int nboxes;
static int current_frame = -1;

void labels_reset(void) {
  nboxes = 0;
  current_frame = -1;
}

const plot_box *labels_boxes(int *n) {
  *n = nboxes;
  return boxes;
}

static void copy_text(char *dst, const char *src) {
  size_t o = 0;
  for (const char *c = src; *c && o + 1 < PLOT_BOX_TEXT; ++c) {
    if (c[0] == '#' && c[1] == '#') ++c; /* PLplot's escaped '#' */
    dst[o++] = (*c == '\t' || *c == '\n') ? ' ' : *c;
  }
  while (o > 0 && ((unsigned char)dst[o - 1] & 0xC0) == 0x80) --o; /* no cut character */
  if (o > 0 && ((unsigned char)dst[o - 1] & 0x80)) --o;
  dst[o] = '\0';
}

void labels_add(int kind, int frame, double x0, double y0, double x1, double y1,
                const char *text) {
  if (nboxes >= PLOT_MAX_BOXES) return;
  plot_box *b = &boxes[nboxes++];
  b->kind = kind;
  b->frame = frame;
  b->x0 = fmin(x0, x1);
  b->x1 = fmax(x0, x1);
  b->y0 = fmin(y0, y1);
  b->y1 = fmax(y0, y1);
  copy_text(b->text, text ? text : "");
}

int labels_frame(void) {
  PLFLT x0, x1, y0, y1;
  plgvpd(&x0, &x1, &y0, &y1);
  labels_add(PLOT_BOX_FRAME, -1, x0, y0, x1, y1, "");
  current_frame = nboxes - 1;
  return current_frame;
}

int labels_current_frame(void) { return current_frame; }

/* The page in millimetres (one subpage: the page). */
static void page_mm(double *w, double *h) {
  PLFLT x0, x1, y0, y1;
  plgspa(&x0, &x1, &y0, &y1);
  *w = x1 - x0 > 0 ? x1 - x0 : 1.0;
  *h = y1 - y0 > 0 ? y1 - y0 : 1.0;
}

static double char_mm(void) {
  PLFLT def, ht;
  plgchr(&def, &ht);
  return ht;
}

/* DejaVu Sans' advance widths [em] of ASCII 32..126. */
static const double advance[95] = {
    0.318, 0.400, 0.460, 0.838, 0.636, 0.950, 0.780, 0.275, 0.390, 0.390, 0.500, 0.838,
    0.318, 0.361, 0.318, 0.337, 0.636, 0.636, 0.636, 0.636, 0.636, 0.636, 0.636, 0.636,
    0.636, 0.636, 0.337, 0.337, 0.838, 0.838, 0.838, 0.531, 1.000, 0.684, 0.686, 0.698,
    0.770, 0.632, 0.575, 0.775, 0.752, 0.295, 0.295, 0.656, 0.557, 0.863, 0.748, 0.787,
    0.603, 0.787, 0.695, 0.635, 0.611, 0.732, 0.684, 0.989, 0.685, 0.611, 0.685, 0.390,
    0.337, 0.390, 0.838, 0.500, 0.500, 0.613, 0.635, 0.550, 0.635, 0.615, 0.352, 0.635,
    0.634, 0.278, 0.278, 0.579, 0.278, 0.974, 0.634, 0.612, 0.635, 0.635, 0.411, 0.521,
    0.392, 0.634, 0.592, 0.818, 0.592, 0.592, 0.525, 0.636, 0.337, 0.636, 0.838};

#define EM_PER_CHAR_HEIGHT 1.34
#define ASCENT 0.55
#define DESCENT 0.82

/* Width of text in em. */
static double text_em(const char *text) {
  double w = 0.0;
  for (const unsigned char *c = (const unsigned char *)text; *c; ++c) {
    if (c[0] == '#' && c[1] == '#') ++c;
    if (*c >= 32 && *c < 127)
      w += advance[*c - 32];
    else if ((*c & 0xC0) != 0x80 && *c >= 0x80) /* the lead byte of a character */
      w += 0.84;
  }
  return w;
}

void labels_text_size(const char *text, double *w, double *h) {
  double pw, ph;
  page_mm(&pw, &ph);
  const double ht = char_mm();
  *w = text_em(text) * EM_PER_CHAR_HEIGHT * ht / pw;
  *h = (ASCENT + DESCENT) * ht / ph;
}

void labels_world_to_page(double x, double y, double *px, double *py) {
  PLFLT vx0, vx1, vy0, vy1, wx0, wx1, wy0, wy1;
  plgvpd(&vx0, &vx1, &vy0, &vy1);
  plgvpw(&wx0, &wx1, &wy0, &wy1);
  *px = vx0 + (x - wx0) / (wx1 - wx0) * (vx1 - vx0);
  *py = vy0 + (y - wy0) / (wy1 - wy0) * (vy1 - vy0);
}

void labels_page_to_world(double px, double py, double *x, double *y) {
  PLFLT vx0, vx1, vy0, vy1, wx0, wx1, wy0, wy1;
  plgvpd(&vx0, &vx1, &vy0, &vy1);
  plgvpw(&wx0, &wx1, &wy0, &wy1);
  *x = wx0 + (px - vx0) / (vx1 - vx0) * (wx1 - wx0);
  *y = wy0 + (py - vy0) / (vy1 - vy0) * (wy1 - wy0);
}

/* The box of text whose reference point is (rx, ry) [page mm], running along the unit vector
 * (ux, uy) [mm], justified `just` along it; in page fractions. */
static void text_box(double rx, double ry, double ux, double uy, double just, const char *text,
                     double pw, double ph, plot_box *b) {
  const double ht = char_mm(), len = text_em(text) * EM_PER_CHAR_HEIGHT * ht;
  const double nx = -uy, ny = ux; /* towards the ascenders */
  double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
  for (int i = 0; i < 4; ++i) {
    const double a = (i & 1) ? (1.0 - just) * len : -just * len;
    const double n = (i & 2) ? ASCENT * ht : -DESCENT * ht;
    const double x = rx + a * ux + n * nx, y = ry + a * uy + n * ny;
    x0 = fmin(x0, x), x1 = fmax(x1, x), y0 = fmin(y0, y), y1 = fmax(y1, y);
  }
  b->x0 = x0 / pw, b->x1 = x1 / pw, b->y0 = y0 / ph, b->y1 = y1 / ph;
}

static void ptex_box(double x, double y, double dx, double dy, double just, const char *text,
                     plot_box *b) {
  double pw, ph, px, py, qx, qy;
  page_mm(&pw, &ph);
  labels_world_to_page(x, y, &px, &py);
  labels_world_to_page(x + dx, y + dy, &qx, &qy);
  double ux = (qx - px) * pw, uy = (qy - py) * ph, u = hypot(ux, uy);
  if (!(u > 0)) ux = 1, uy = 0, u = 1;
  text_box(px * pw, py * ph, ux / u, uy / u, just, text, pw, ph, b);
}

void labels_box_at(double x, double y, double just, const char *text, plot_box *b) {
  memset(b, 0, sizeof *b);
  ptex_box(x, y, 1.0, 0.0, just, text, b);
  copy_text(b->text, text);
}

void label_text(int kind, double x, double y, double dx, double dy, double just,
                const char *text) {
  plot_box b;
  ptex_box(x, y, dx, dy, just, text, &b);
  labels_add(kind, kind == PLOT_BOX_IN ? current_frame : -1, b.x0, b.y0, b.x1, b.y1, text);
  plptex(x, y, dx, dy, just, text);
}

void label_ptex(double x, double y, double dx, double dy, double just, const char *text) {
  label_text(PLOT_BOX_IN, x, y, dx, dy, just, text);
}

void label_mtex(const char *side, double disp, double pos, double just, const char *text) {
  PLFLT vx0, vx1, vy0, vy1;
  plgvpd(&vx0, &vx1, &vy0, &vy1);
  double pw, ph;
  page_mm(&pw, &ph);
  const double ht = char_mm();
  double rx, ry, ux = 1, uy = 0;
  switch (side[0]) {
  case 't':
    rx = (vx0 + pos * (vx1 - vx0)) * pw, ry = vy1 * ph + disp * ht;
    break;
  case 'b':
    rx = (vx0 + pos * (vx1 - vx0)) * pw, ry = vy0 * ph - disp * ht;
    break;
  case 'l':
    rx = vx0 * pw - disp * ht, ry = (vy0 + pos * (vy1 - vy0)) * ph, ux = 0, uy = 1;
    break;
  default: /* 'r' */
    rx = vx1 * pw + disp * ht, ry = (vy0 + pos * (vy1 - vy0)) * ph, ux = 0, uy = 1;
    break;
  }
  plot_box b;
  text_box(rx, ry, ux, uy, just, text, pw, ph, &b);
  labels_add(PLOT_BOX_OUT, -1, b.x0, b.y0, b.x1, b.y1, text);
  plmtex(side, disp, pos, just, text);
}

static int overlap(const plot_box *a, const plot_box *b) {
  const double eps = 1e-6;
  return a->x0 < b->x1 - eps && b->x0 < a->x1 - eps && a->y0 < b->y1 - eps &&
         b->y0 < a->y1 - eps;
}

int labels_free(const plot_box *b, int frame) {
  if (frame >= 0 && frame < nboxes) {
    const plot_box *f = &boxes[frame];
    if (b->x0 < f->x0 || b->x1 > f->x1 || b->y0 < f->y0 || b->y1 > f->y1) return 0;
  }
  if (b->x0 < 0 || b->y0 < 0 || b->x1 > 1 || b->y1 > 1) return 0;
  for (int i = 0; i < nboxes; ++i) {
    if (boxes[i].kind == PLOT_BOX_FRAME) {
      if (frame < 0 && overlap(b, &boxes[i])) return 0; /* outside: crosses no frame */
      continue;
    }
    if (overlap(b, &boxes[i])) return 0;
  }
  return 1;
}

typedef struct labels_file {
  int w, h;
} labels_file;

static pneu_status write_boxes(FILE *f, void *ctx, pneu_error *err) {
  const labels_file *lf = ctx;
  static const char *const kind[] = {"frame", "in", "out", "legend"};
  if (fprintf(f, "# pneudrive plot labels: page %d %d\n", lf->w, lf->h) < 0)
    return pneu_error_set(err, PNEU_EIO, "cannot write the plot's labels");
  for (int i = 0; i < nboxes; ++i) {
    const plot_box *b = &boxes[i];
    if (fprintf(f, "%s\t%d\t%.5f\t%.5f\t%.5f\t%.5f\t%s\n", kind[b->kind], b->frame, b->x0,
                b->y0, b->x1, b->y1, b->text) < 0)
      return pneu_error_set(err, PNEU_EIO, "cannot write the plot's labels");
  }
  return PNEU_OK;
}

pneu_status labels_write(const char *path, int page_w, int page_h, pneu_error *err) {
  if (!path) return PNEU_OK;
  labels_file lf = {page_w, page_h};
  return pneu_file_write_atomic(path, write_boxes, &lf, err);
}
