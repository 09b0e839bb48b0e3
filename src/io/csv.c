/*
 * Trace → CSV, written atomically (include/pneudrive/io.h): the rows go to a temporary file
 * created with mkstemp() next to the target, which is flushed, fsync()ed, closed (checked) and
 * renamed over the target. On any failure the temporary file is removed and an existing target
 * is left as it was. The new file gets the mode of the file it replaces, or 0666 & ~umask.
 */
#define _POSIX_C_SOURCE 200809L

#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "pneudrive/io.h"

/* The process umask without changing it (Linux /proc); 022 if unknown. */
static mode_t current_umask(void) {
  mode_t mask = 022;
  FILE *f = fopen("/proc/self/status", "r");
  if (!f) return mask;
  char line[256];
  while (fgets(line, sizeof line, f)) {
    if (strncmp(line, "Umask:", 6) == 0) {
      mask = (mode_t)(strtoul(line + 6, NULL, 8) & 0777);
      break;
    }
  }
  fclose(f);
  return mask;
}

static int write_rows(FILE *f, const pneu_trace *tr) {
  for (int c = 0; c < PNEU_COL_COUNT; ++c)
    if (fprintf(f, "%s%s", c ? "," : "", pneu_column_name(c)) < 0) return -1;
  if (fputc('\n', f) == EOF) return -1;
  for (size_t r = 0; r < tr->rows; ++r) {
    const double *row = pneu_trace_row(tr, r);
    for (int c = 0; c < PNEU_COL_COUNT; ++c)
      if (fprintf(f, "%s%.9g", c ? "," : "", row[c]) < 0) return -1;
    if (fputc('\n', f) == EOF) return -1;
  }
  return ferror(f) ? -1 : 0;
}

pneu_status pneu_trace_write_csv(const pneu_trace *tr, const char *path, pneu_error *err) {
  if (!tr || !path || !*path)
    return pneu_error_set(err, PNEU_EINVAL, "write CSV: no trace or no output path");
  if (tr->rows > 0 && !tr->data)
    return pneu_error_set(err, PNEU_EINVAL, "write CSV %s: trace has %zu rows but no data", path,
                          tr->rows);
  size_t plen = strlen(path);
  if (path[plen - 1] == '/')
    return pneu_error_set(err, PNEU_EINVAL, "write CSV %s: the path names a directory", path);

  /* Temporary file "<dir>/.<base>.XXXXXX" in the target's directory. */
  const char *slash = strrchr(path, '/');
  size_t dlen = slash ? (size_t)(slash - path) : 0;
  const char *base = slash ? slash + 1 : path;
  char *tmp = malloc(plen + 16);
  if (!tmp) return pneu_error_set(err, PNEU_ENOMEM, "write CSV %s: out of memory", path);
  if (slash)
    sprintf(tmp, "%.*s/.%s.XXXXXX", (int)dlen, path, base);
  else
    sprintf(tmp, ".%s.XXXXXX", base);

  int fd = mkstemp(tmp);
  if (fd < 0) {
    int e = errno;
    pneu_status st = pneu_error_set(err, PNEU_EIO, "cannot write %s: cannot create a temporary file %s: %s",
                                    path, tmp, strerror(e));
    free(tmp);
    return st;
  }
  struct stat sb;
  if (stat(path, &sb) == 0 && S_ISREG(sb.st_mode))
    (void)fchmod(fd, sb.st_mode & 07777);
  else
    (void)fchmod(fd, 0666 & ~current_umask());

  const char *what = "write";
  errno = 0;
  FILE *f = fdopen(fd, "w");
  if (!f) {
    what = "open";
    goto fail;
  }
  if (write_rows(f, tr) != 0) goto fail;
  what = "flush";
  errno = 0;
  if (fflush(f) != 0) goto fail;
  what = "sync";
  errno = 0;
  if (fsync(fileno(f)) != 0) goto fail;
  what = "close";
  errno = 0;
  {
    int rc = fclose(f);
    f = NULL;
    fd = -1;
    if (rc != 0) goto fail;
  }
  what = "rename the temporary file onto";
  errno = 0;
  if (rename(tmp, path) != 0) goto fail;

  /* Make the rename itself durable; best effort. */
  {
    char *dir = malloc(dlen + 2);
    if (dir) {
      if (slash && dlen > 0)
        sprintf(dir, "%.*s", (int)dlen, path);
      else
        strcpy(dir, slash ? "/" : ".");
      int dfd = open(dir, O_RDONLY);
      if (dfd >= 0) {
        (void)fsync(dfd);
        close(dfd);
      }
      free(dir);
    }
  }
  free(tmp);
  pneu_error_clear(err);
  return PNEU_OK;

fail: {
  int e = errno ? errno : EIO;
  if (f)
    fclose(f);
  else if (fd >= 0)
    close(fd);
  unlink(tmp);
  free(tmp);
  return pneu_error_set(err, PNEU_EIO, "cannot %s %s: %s", what, path, strerror(e));
}
}
