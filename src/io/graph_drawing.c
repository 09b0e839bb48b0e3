/*
 * The circuit's drawing as strokes (pneu_drawing, include/pneudrive/graph.h): Graphviz's layout
 * rendered to its xdot drawing operations (src/io/graph.c), each attribute's text parsed by
 * libxdot (parseXDot) and turned into the few strokes a page can draw: polylines, filled
 * polygons and texts, in Graphviz's points with y up. Ellipses become 48-gons and cubic
 * B-spline segments 12 chords each. The PDF report draws them with PLplot (src/io/plot.c), so the
 * schematic there is vector graphics whose texts are text (pdftotext reads the names).
 */
#define _POSIX_C_SOURCE 200809L /* strdup */
#include "io/graph_drawing.h"

#include <graphviz/xdot.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

enum { ELLIPSE_SIDES = 48, BEZIER_CHORDS = 12 };

typedef struct pen {
  unsigned char fill[3], line[3];
  int fill_none, line_none;
  double size; /* font size [pt] */
} pen;

/* "#rrggbb" or "#rrggbbaa" into rgb; *none for "none", "transparent" or a zero alpha; any other
 * name black. */
static void colour(const char *s, unsigned char rgb[3], int *none) {
  *none = 0;
  rgb[0] = rgb[1] = rgb[2] = 0;
  if (!s || strcmp(s, "none") == 0 || strcmp(s, "transparent") == 0 || strcmp(s, "invis") == 0) {
    *none = 1;
    return;
  }
  if (strcmp(s, "white") == 0) {
    rgb[0] = rgb[1] = rgb[2] = 255;
    return;
  }
  const size_t n = strlen(s);
  if (s[0] != '#' || (n != 7 && n != 9)) return;
  for (int k = 0; k < 3; ++k) {
    char h[3] = {s[1 + 2 * k], s[2 + 2 * k], 0};
    rgb[k] = (unsigned char)strtol(h, NULL, 16);
  }
  if (n == 9) {
    char h[3] = {s[7], s[8], 0};
    *none = strtol(h, NULL, 16) == 0;
  }
}

/* A new stroke of n points; NULL out of memory. */
static pneu_draw_op *add(pneu_drawing *d, int kind, int n, const unsigned char rgb[3]) {
  if (d->nops == d->cap) {
    const int cap = d->cap ? 2 * d->cap : 64;
    pneu_draw_op *ops = realloc(d->ops, (size_t)cap * sizeof *ops);
    if (!ops) return NULL;
    d->ops = ops;
    d->cap = cap;
  }
  pneu_draw_op *op = &d->ops[d->nops];
  memset(op, 0, sizeof *op);
  op->x = malloc((size_t)(n > 0 ? n : 1) * 2 * sizeof *op->x);
  if (!op->x) return NULL;
  op->y = op->x + (n > 0 ? n : 1);
  op->kind = kind;
  op->n = n;
  memcpy(op->rgb, rgb, 3);
  ++d->nops;
  return op;
}

/* A polygon's or polyline's points, closed if asked (an outline), as a line or a fill. */
static int points(pneu_drawing *d, const xdot_polyline *pl, int kind, int close,
                  const unsigned char rgb[3]) {
  pneu_draw_op *op = add(d, kind, pl->cnt + (close && pl->cnt > 0), rgb);
  if (!op) return -1;
  for (int i = 0; i < pl->cnt; ++i) op->x[i] = pl->pts[i].x, op->y[i] = pl->pts[i].y;
  if (close && pl->cnt > 0) op->x[pl->cnt] = op->x[0], op->y[pl->cnt] = op->y[0];
  return 0;
}

/* A cubic B-spline (1 + 3k control points) as chords. */
static int bezier(pneu_drawing *d, const xdot_polyline *pl, int kind, const unsigned char rgb[3]) {
  const int segs = pl->cnt >= 4 ? (pl->cnt - 1) / 3 : 0;
  pneu_draw_op *op = add(d, kind, segs * BEZIER_CHORDS + 1, rgb);
  if (!op) return -1;
  if (segs == 0) {
    op->n = 0;
    return 0;
  }
  int m = 0;
  op->x[m] = pl->pts[0].x, op->y[m++] = pl->pts[0].y;
  for (int s = 0; s < segs; ++s) {
    const xdot_point *p = &pl->pts[3 * s];
    for (int k = 1; k <= BEZIER_CHORDS; ++k) {
      const double t = (double)k / BEZIER_CHORDS, u = 1 - t;
      const double a = u * u * u, b = 3 * u * u * t, c = 3 * u * t * t, e = t * t * t;
      op->x[m] = a * p[0].x + b * p[1].x + c * p[2].x + e * p[3].x;
      op->y[m++] = a * p[0].y + b * p[1].y + c * p[2].y + e * p[3].y;
    }
  }
  return 0;
}

static int ellipse(pneu_drawing *d, const xdot_rect *r, int kind, const unsigned char rgb[3]) {
  pneu_draw_op *op = add(d, kind, ELLIPSE_SIDES + 1, rgb);
  if (!op) return -1;
  for (int k = 0; k <= ELLIPSE_SIDES; ++k) {
    const double a = 2 * 3.14159265358979323846 * k / ELLIPSE_SIDES;
    op->x[k] = r->x + r->w * cos(a); /* xdot: centre and radii */
    op->y[k] = r->y + r->h * sin(a);
  }
  return 0;
}

static int text_op(pneu_drawing *d, const xdot_text *t, const pen *p) {
  pneu_draw_op *op = add(d, PNEU_DRAW_TEXT, 1, p->line);
  if (!op) return -1;
  op->x[0] = t->x;
  op->y[0] = t->y;
  op->size = p->size;
  op->align = t->align == xd_left ? 0.0 : t->align == xd_right ? 1.0 : 0.5;
  op->text = strdup(t->text ? t->text : "");
  return op->text ? 0 : -1;
}

static int filled(xdot_kind k) {
  return k == xd_filled_polygon || k == xd_filled_bezier || k == xd_filled_ellipse;
}

/* A shape's points as a stroke of kind (a polygon's outline closed); 0 for what is no shape. */
static int shape(pneu_drawing *d, const xdot_op *o, int kind, const unsigned char rgb[3]) {
  switch (o->kind) {
    case xd_filled_polygon:
    case xd_unfilled_polygon: return points(d, &o->u.polygon, kind, kind == PNEU_DRAW_LINE, rgb);
    case xd_polyline: return kind == PNEU_DRAW_LINE ? points(d, &o->u.polyline, kind, 0, rgb) : 0;
    case xd_filled_bezier:
    case xd_unfilled_bezier: return bezier(d, &o->u.bezier, kind, rgb);
    case xd_filled_ellipse:
    case xd_unfilled_ellipse: return ellipse(d, &o->u.ellipse, kind, rgb);
    default: return 0;
  }
}

int pneu_drawing_add_xdot(pneu_drawing *d, const char *text) {
  if (!text || !*text) return 0;
  char *copy = strdup(text); /* parseXDot takes a char * */
  xdot *x = copy ? parseXDot(copy) : NULL;
  free(copy);
  if (!x) return -1;
  pen p = {{0, 0, 0}, {0, 0, 0}, 1, 0, 14.0};
  int rc = 0;
  for (int i = 0; i < x->cnt && rc == 0; ++i) {
    const xdot_op *o = &x->ops[i];
    switch (o->kind) {
      case xd_fill_color: colour(o->u.color, p.fill, &p.fill_none); break;
      case xd_pen_color: colour(o->u.color, p.line, &p.line_none); break;
      case xd_font: p.size = o->u.font.size; break;
      case xd_text:
        if (!p.line_none) rc = text_op(d, &o->u.text, &p);
        break;
      default: /* a shape, filled and outlined or outlined; styles, images, gradients, font
                  characteristics are not drawn */
        if (filled(o->kind) && !p.fill_none) rc = shape(d, o, PNEU_DRAW_FILL, p.fill);
        if (!rc && !p.line_none) rc = shape(d, o, PNEU_DRAW_LINE, p.line);
        break;
    }
  }
  freeXDot(x);
  return rc;
}

void pneu_drawing_free(pneu_drawing *d) {
  if (!d) return;
  for (int i = 0; i < d->nops; ++i) {
    free(d->ops[i].x);
    free(d->ops[i].text);
  }
  free(d->ops);
  memset(d, 0, sizeof *d);
}
