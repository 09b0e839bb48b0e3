/* Positions of keys in a JSON text (jansson keeps none): shared by the parameter loader and the
 * fit's target files; and the writing of JSON strings and numbers. Private to the library. */
#ifndef PNEU_IO_JSONPOS_H
#define PNEU_IO_JSONPOS_H

#include <stddef.h>
#include <stdio.h>

/** Line and column (1-based) of the key or array element at `path` ("a.b", "targets[2].tol");
 * returns 1 if found. */
int pneu_json_locate(const char *text, size_t len, const char *path, int *line, int *col);

/** Write s as a JSON string literal (quotes, escapes); 0 on success, -1 on a write error. */
int pneu_json_put_string(FILE *f, const char *s);

/** v as the shortest of %.15g / %.17g that reads back as v (for values written to be read). */
void pneu_json_fmt_num(double v, char *buf, size_t size);

#endif
