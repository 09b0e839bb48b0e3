/**
 * @file graph.h
 * The circuit as a picture: a drive's netlist (pneudrive/netlist.h) drawn as a pneumatic
 * diagram with Graphviz (libgvc, the dot layout engine), so that an engineer can check what a
 * parameter file builds. One node per component the netlist reports, one edge per link; the
 * shapes follow the component type in the spirit of ISO 1219-1 (a circle for a pressure
 * source, a triangle for an exhaust, rectangles for cylinder chambers and rounded ones for
 * lines and channels, )( for restrictions, )(◇ for throttles with a check valve, ≋ for
 * mufflers, side-by-side squares for distributors), gas links
 * solid, mechanical links double, signal links dashed, and a legend of the types present.
 * Nodes show the component's name, its label and its key values in datasheet units (mm, cm²,
 * cm³, bar, g, N/mm, l/(s·bar)); a type the drawing does not know is drawn as a dashed box
 * with its type name, so every component appears.
 *
 * Not thread-safe: Graphviz keeps process-wide state, and its message handler (agseterrf) is
 * replaced while drawing so that its warnings and errors end up in the one-line pneu_error
 * instead of on stderr.
 */
#ifndef PNEUDRIVE_GRAPH_H
#define PNEUDRIVE_GRAPH_H

#include <stdio.h>

#include "pneudrive/export.h"
#include "pneudrive/netlist.h"
#include "pneudrive/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Drawing formats, chosen from the file name's extension. */
typedef enum pneu_graph_format {
  PNEU_GRAPH_NONE = -1, /**< unknown extension */
  PNEU_GRAPH_DOT = 0,   /**< .dot, .gv: the DOT text, not laid out */
  PNEU_GRAPH_SVG = 1,   /**< .svg, laid out by dot, Graphviz's SVG renderer */
  PNEU_GRAPH_PNG = 2    /**< .png, laid out by dot, Graphviz's cairo renderer */
} pneu_graph_format;

/** Format of a file name by its extension (case-insensitive); PNEU_GRAPH_NONE if unknown. */
PNEU_API pneu_graph_format pneu_graph_format_of(const char *path);

/** Drawing options. */
typedef struct pneu_graph_options {
  const char *title; /**< heading of the drawing, e.g. "paper.json (program level)"; NULL: none */
  int dpi;           /**< PNG resolution in dots per inch, 36 to 600 (default 96) */
  int legend;        /**< 1 (default): draw the legend node */
} pneu_graph_options;

/** Default options: no title, 96 dpi, a legend. */
PNEU_API void pneu_graph_default_options(pneu_graph_options *opt);

/**
 * Write the DOT text of the drawing to f. Its nodes are "c<i>" for component i (in the
 * netlist's order) and "legend"; its edges are "c<i> -> c<j>", one per link, in the netlist's
 * order, tail and head chosen so that positive flow and signals run along the edge (a
 * restriction's port "a" is its inlet, "b" its outlet). opt may be NULL (defaults).
 */
PNEU_API pneu_status pneu_graph_write_dot(const pneu_netlist *nl, const pneu_graph_options *opt,
                                          FILE *f, pneu_error *err);

/**
 * Draw the netlist into `path`, in the format of its extension (pneu_graph_format_of): DOT text,
 * or laid out by dot and rendered to SVG or PNG in memory. Written atomically
 * (pneu_file_write_atomic, so inside an output transaction it waits for the commit); a failure
 * (unknown extension: PNEU_EINVAL; Graphviz failing to lay out or render: PNEU_EIO; the file
 * cannot be written) leaves no file and an existing `path` untouched. The message is one line
 * and names the file; Graphviz's own messages are folded into it. opt may be NULL (defaults).
 */
PNEU_API pneu_status pneu_graph_write(const pneu_netlist *nl, const char *path,
                                      const pneu_graph_options *opt, pneu_error *err);

/** A stroke of a drawing (pneu_drawing): a polyline, a filled polygon or a text. */
typedef enum pneu_draw_kind { PNEU_DRAW_LINE = 0, PNEU_DRAW_FILL = 1, PNEU_DRAW_TEXT = 2 } pneu_draw_kind;
typedef struct pneu_draw_op {
  int kind;             /**< pneu_draw_kind */
  int n;                /**< points */
  double *x, *y;        /**< [pt], y up; a text: x[0], y[0] on its baseline */
  unsigned char rgb[3]; /**< the line's, fill's or text's colour */
  double size;          /**< a text's font size [pt] */
  double align;         /**< a text: 0 left, 0.5 centre, 1 right of its point */
  char *text;           /**< a text, UTF-8 */
} pneu_draw_op;

/** The circuit's drawing as strokes, in Graphviz's points (y up) inside [0, width] x [0, height]:
 * what pneu_plot_document puts on a page. */
typedef struct pneu_drawing {
  double width, height;
  int nops, cap;
  pneu_draw_op *ops;
} pneu_drawing;

/**
 * The drawing pneu_graph_write would render to SVG, laid out by dot, as strokes (*d, zeroed
 * first; pneu_drawing_free it): every node's, edge's and label's lines, fills and texts (the
 * components' names are texts). Failures as pneu_graph_write's (the message names "drawing").
 */
PNEU_API pneu_status pneu_graph_drawing(const pneu_netlist *nl, const pneu_graph_options *opt,
                                        pneu_drawing *d, pneu_error *err);
/** Free what pneu_graph_drawing allocated (d zeroed; NULL or a zeroed d is fine). */
PNEU_API void pneu_drawing_free(pneu_drawing *d);

#ifdef __cplusplus
}
#endif
#endif
