/*
 * Atomic output files (src/io/outfile.h, pneu_file_write_atomic in include/pneudrive/output.h).
 *
 * Same protocol as the CSV writer (src/io/csv.c): mkstemp() next to the target, write, flush,
 * fsync, close (checked), rename over the target, fsync the directory (best effort). The new
 * file gets the mode of the file it replaces, or 0666 & ~umask. Targets that exist but are not
 * regular files (directories, devices, FIFOs) are refused rather than replaced.
 */
#define _POSIX_C_SOURCE 200809L

#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "io/outfile.h"
#include "pneudrive/output.h"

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

pneu_status pneu_tmp_create(pneu_tmpfile *t, const char *path, const char *what, int *fd_out,
                            pneu_error *err) {
  t->tmp = NULL;
  t->path = path;
  if (fd_out) *fd_out = -1;
  if (!path || !*path) return pneu_error_set(err, PNEU_EINVAL, "write %s: no output path", what);
  size_t plen = strlen(path);
  struct stat sb;
  if (path[plen - 1] == '/' || (stat(path, &sb) == 0 && S_ISDIR(sb.st_mode)))
    return pneu_error_set(err, PNEU_EINVAL, "cannot write %s %s: the path names a directory", what,
                          path);
  int exists = stat(path, &sb) == 0;
  if (exists && !S_ISREG(sb.st_mode))
    return pneu_error_set(err, PNEU_EINVAL,
                          "cannot write %s %s: it exists and is not a regular file", what, path);

  const char *slash = strrchr(path, '/');
  size_t dlen = slash ? (size_t)(slash - path) : 0;
  const char *base = slash ? slash + 1 : path;
  char *tmp = malloc(plen + 16);
  if (!tmp) return pneu_error_set(err, PNEU_ENOMEM, "write %s %s: out of memory", what, path);
  if (slash)
    sprintf(tmp, "%.*s/.%s.XXXXXX", (int)dlen, path, base);
  else
    sprintf(tmp, ".%s.XXXXXX", base);
  int fd = mkstemp(tmp);
  if (fd < 0) {
    int e = errno;
    pneu_status st = pneu_error_set(
        err, PNEU_EIO, "cannot write %s %s: cannot create a temporary file in its directory: %s",
        what, path, strerror(e));
    free(tmp);
    return st;
  }
  (void)fchmod(fd, exists ? (sb.st_mode & 07777) : (0666 & ~current_umask()));
  if (fd_out)
    *fd_out = fd;
  else
    close(fd);
  t->tmp = tmp;
  return PNEU_OK;
}

void pneu_tmp_abort(pneu_tmpfile *t) {
  if (!t || !t->tmp) return;
  unlink(t->tmp);
  free(t->tmp);
  t->tmp = NULL;
}

static void sync_dir(const char *path) {
  const char *slash = strrchr(path, '/');
  size_t dlen = slash ? (size_t)(slash - path) : 0;
  char *dir = malloc(dlen + 2);
  if (!dir) return;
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

pneu_status pneu_tmp_commit(pneu_tmpfile *t, const char *what, pneu_error *err) {
  const char *step = "sync";
  errno = 0;
  int fd = open(t->tmp, O_RDONLY);
  if (fd < 0) goto fail;
  if (fsync(fd) != 0) {
    int e = errno;
    close(fd);
    errno = e;
    goto fail;
  }
  close(fd);
  step = "rename the temporary file onto";
  errno = 0;
  if (rename(t->tmp, t->path) != 0) goto fail;
  sync_dir(t->path);
  free(t->tmp);
  t->tmp = NULL;
  return PNEU_OK;
fail: {
  int e = errno ? errno : EIO;
  pneu_tmp_abort(t);
  return pneu_error_set(err, PNEU_EIO, "cannot %s %s %s: %s", step, what, t->path, strerror(e));
}
}

pneu_status pneu_file_write_atomic(const char *path, pneu_file_writer write, void *ctx,
                                   pneu_error *err) {
  if (!write) return pneu_error_set(err, PNEU_EINVAL, "write %s: no writer", path ? path : "");
  pneu_tmpfile t;
  int fd;
  pneu_status st = pneu_tmp_create(&t, path, "file", &fd, err);
  if (st != PNEU_OK) return st;
  FILE *f = fdopen(fd, "w");
  if (!f) {
    int e = errno;
    close(fd);
    pneu_tmp_abort(&t);
    return pneu_error_set(err, PNEU_EIO, "cannot write %s: %s", path, strerror(e));
  }
  st = write(f, ctx, err);
  errno = 0;
  if (st == PNEU_OK && (fflush(f) != 0 || ferror(f))) {
    int e = errno ? errno : EIO;
    st = pneu_error_set(err, PNEU_EIO, "cannot write %s: %s", path, strerror(e));
  }
  errno = 0;
  if (fclose(f) != 0 && st == PNEU_OK) {
    int e = errno ? errno : EIO;
    st = pneu_error_set(err, PNEU_EIO, "cannot close %s: %s", path, strerror(e));
  }
  if (st != PNEU_OK) {
    pneu_tmp_abort(&t);
    return st;
  }
  st = pneu_tmp_commit(&t, "file", err);
  if (st == PNEU_OK) pneu_error_clear(err);
  return st;
}
