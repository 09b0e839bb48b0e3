/* Private: reading a whole (small) input file into memory, for the readers that parse a text at
 * once (parameter files, fit targets and traces). The callers word their own messages. */
#ifndef PNEU_IO_TEXTFILE_H
#define PNEU_IO_TEXTFILE_H

#include <stddef.h>

typedef enum pneu_text_status {
  PNEU_TEXT_OK = 0,
  PNEU_TEXT_OPEN,   /* fopen failed (errno in *err_no) */
  PNEU_TEXT_READ,   /* a read error (errno in *err_no) */
  PNEU_TEXT_NOMEM,  /* out of memory */
  PNEU_TEXT_TOOBIG  /* the file has max bytes or more */
} pneu_text_status;

/*
 * Read the file at path into a malloc'd buffer *text of *len bytes plus a terminating NUL (NUL
 * bytes inside are kept). A file of max bytes or more is refused. On failure *text is NULL and
 * *err_no is the errno of the failed fopen or read (0 for NOMEM and TOOBIG).
 */
pneu_text_status pneu_text_read(const char *path, size_t max, char **text, size_t *len,
                                int *err_no);

#endif
