/* Positions of keys in a JSON text (jansson keeps none) and the cost bound of a text: shared by
 * the parameter loader and the fit's target files (src/io/jsonpos.c); and the writing of JSON
 * strings and numbers (src/io/config_write.c). Private to the library. */
#ifndef PNEU_IO_JSONPOS_H
#define PNEU_IO_JSONPOS_H

#include "pneudrive/export.h"

#include <stddef.h>
#include <stdio.h>

#include "pneudrive/io.h" /* pneu_json_put_string, public */

/** Line and column (1-based) of the key or array element at `path` ("a.b", "targets[2].tol");
 * returns 1 if found. */
PNEU_LAYER_API int pneu_json_locate(const char *text, size_t len, const char *path, int *line, int *col);

/** Byte offset of the key or array element at `path`; 1 if found. */
int pneu_json_find(const char *text, size_t len, const char *path, size_t *off);

/** The bytes [*start, *end) of the value of the key or array element at `path`; 1 if found. */
int pneu_json_value_span(const char *text, size_t len, const char *path, size_t *start,
                         size_t *end);

/** Line and column (1-based, columns in UTF-8 code points) of byte offset off. */
PNEU_LAYER_API void pneu_json_linecol(const char *text, size_t len, size_t off, int *line, int *col);

/** The key path of the last key or array element that starts before byte `before` (malloc'd,
 * free() it) and its offset in *off; NULL if there is none (or out of memory). */
char *pneu_json_last_before(const char *text, size_t len, size_t before, size_t *off);

/** JSON white space. */
int pneu_json_is_ws(char c);

typedef enum pneu_json_excess {
  PNEU_JSON_FITS = 0,
  PNEU_JSON_TOO_DEEP, /* an array or object nested deeper than max_depth, opened at *off */
  PNEU_JSON_TOO_MANY  /* more than max_values values; the one beyond starts after *off */
} pneu_json_excess;

/** Measure a text before parsing it: nesting depth and number of values (strings are skipped
 * over; malformed text is left to the parser). One pass, no allocation. */
PNEU_LAYER_API pneu_json_excess pneu_json_bound(const char *text, size_t len, size_t max_depth,
                                 size_t max_values, size_t *off);

/** v as the shortest of %.15g / %.17g that reads back as v (for values written to be read). */
void pneu_json_fmt_num(double v, char *buf, size_t size);

#endif
