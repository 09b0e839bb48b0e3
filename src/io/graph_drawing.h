/* Private: a drawing's strokes from Graphviz's xdot drawing operations (src/io/graph_drawing.c),
 * for pneu_graph_drawing (src/io/graph.c). */
#ifndef PNEU_IO_GRAPH_DRAWING_H
#define PNEU_IO_GRAPH_DRAWING_H

#include "pneudrive/graph.h"

/* Append the strokes of one xdot attribute's text ("c 7 -#000000 p 4 ..."): polygons, ellipses,
 * B-splines and polylines as polylines or filled polygons, texts with their font size; colours
 * "#rrggbb[aa]" (other names black, "none"/"transparent" not drawn). 0, or -1 out of memory or
 * text xdot cannot parse. */
int pneu_drawing_add_xdot(pneu_drawing *d, const char *text);

#endif
