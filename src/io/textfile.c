/* Reading a whole input file into memory (src/io/textfile.h). */
#include "io/textfile.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>

pneu_text_status pneu_text_read(const char *path, size_t max, char **text, size_t *len,
                                int *err_no) {
  *text = NULL;
  *len = 0;
  *err_no = 0;
  FILE *f = fopen(path, "rb");
  if (!f) {
    *err_no = errno;
    return PNEU_TEXT_OPEN;
  }
  size_t cap = 4096, n = 0;
  char *buf = malloc(cap + 1);
  pneu_text_status st = PNEU_TEXT_OK;
  if (!buf) {
    st = PNEU_TEXT_NOMEM;
    goto done;
  }
  for (;;) {
    if (n == cap) {
      if (cap >= max) {
        st = PNEU_TEXT_TOOBIG;
        goto done;
      }
      char *nb = realloc(buf, 2 * cap + 1);
      if (!nb) {
        st = PNEU_TEXT_NOMEM;
        goto done;
      }
      buf = nb;
      cap *= 2;
    }
    size_t got = fread(buf + n, 1, cap - n, f);
    n += got;
    if (got == 0) break;
  }
  if (ferror(f)) {
    *err_no = errno;
    st = PNEU_TEXT_READ;
    goto done;
  }
  buf[n] = '\0';
  *text = buf;
  *len = n;
  buf = NULL;
done:
  free(buf);
  fclose(f);
  return st;
}
