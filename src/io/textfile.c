/* Reading a whole input file into memory (src/io/textfile.h). */
#define _POSIX_C_SOURCE 200809L /* fdopen */
#include "io/textfile.h"

#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <unistd.h>

const char *pneu_text_kind(int mode) {
  const mode_t m = (mode_t)mode;
  return S_ISDIR(m)    ? "a directory"
         : S_ISFIFO(m) ? "a FIFO"
         : S_ISCHR(m)  ? "a character device"
         : S_ISBLK(m)  ? "a block device"
         : S_ISSOCK(m) ? "a socket"
                       : "a special file";
}

FILE *pneu_text_fopen(const char *path, pneu_text_status *st, int *err_no) {
  *st = PNEU_TEXT_OPEN;
  int fd = open(path, O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY);
  if (fd < 0) {
    *err_no = errno;
    return NULL;
  }
  struct stat sb;
  if (fstat(fd, &sb) != 0) {
    *err_no = errno;
    close(fd);
    return NULL;
  }
  if (!S_ISREG(sb.st_mode)) {
    *st = PNEU_TEXT_NOTREG;
    *err_no = (int)sb.st_mode;
    close(fd);
    return NULL;
  }
  int flags = fcntl(fd, F_GETFL);
  FILE *f = flags < 0 || fcntl(fd, F_SETFL, flags & ~O_NONBLOCK) < 0 ? NULL : fdopen(fd, "rb");
  if (!f) {
    *err_no = errno;
    close(fd);
  }
  return f;
}

pneu_text_status pneu_text_read(const char *path, size_t max, char **text, size_t *len,
                                int *err_no) {
  *text = NULL;
  *len = 0;
  *err_no = 0;
  pneu_text_status open_st;
  FILE *f = pneu_text_fopen(path, &open_st, err_no);
  if (!f) return open_st;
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
