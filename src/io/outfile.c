/*
 * Atomic output files and output transactions (src/io/outfile.h; the public side,
 * pneu_file_write_atomic, pneu_output_*, pneu_file_same, in include/pneudrive/output.h).
 *
 * Protocol of one file: resolve the target (a symbolic link is followed to the file it names:
 * that file is replaced and the link kept), mkstemp() "<target dir>/.<base>.pneudrive-<pid>.
 * XXXXXX", write, flush, fsync, close (each checked), then rename over the target and fsync the
 * directory (best effort). The new file gets the mode of the file it replaces, or 0666 & ~umask.
 * Targets that exist but are not regular files (directories, devices, FIFOs) are refused.
 *
 * Inside a transaction the rename waits for pneu_output_commit, so that a command's outputs are
 * replaced together, after all of them were written, or not at all.
 *
 * The temporary files live in a fixed table of file names, each slot with a sig_atomic_t state,
 * so that a signal handler can remove them with unlink() alone (async-signal-safe). The pid in
 * the name lets a later process recognise the leftovers of one that was killed (SIGKILL): they
 * are removed when a temporary file is next created in that directory, if that pid is gone.
 */
#define _POSIX_C_SOURCE 200809L

#include <ctype.h>
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <pthread.h>
#include <signal.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "io/outfile.h"
#include "pneudrive/output.h"

enum { SLOTS_MAX = 16, SLOT_PATH = 4096, LINKS_MAX = 40 };
enum { SLOT_FREE = 0, SLOT_WRITING = 1, SLOT_STAGED = 2 };

static const char tag[] = ".pneudrive-"; /* in every temporary file's name */

typedef struct tmp_slot {
  volatile sig_atomic_t state;
  unsigned long seq;     /* creation order: the order of the renames of a commit */
  char tmp[SLOT_PATH];    /* temporary file */
  char target[SLOT_PATH]; /* the file it replaces (symbolic links resolved) */
  char shown[SLOT_PATH];  /* the path as given, for messages */
} tmp_slot;

static tmp_slot slots[SLOTS_MAX];
static pthread_mutex_t slots_lock = PTHREAD_MUTEX_INITIALIZER;
static unsigned long slots_seq;
static int staging; /* inside a transaction (pneu_output_begin) */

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

/* Directory part of path into dir ("." if none, "/" for "/x"). 0 if it does not fit. */
static int dir_of(const char *path, char *dir, size_t n) {
  const char *slash = strrchr(path, '/');
  int k = !slash            ? snprintf(dir, n, ".")
          : slash == path   ? snprintf(dir, n, "/")
                            : snprintf(dir, n, "%.*s", (int)(slash - path), path);
  return k > 0 && (size_t)k < n;
}

/*
 * Follow symbolic links of the last component of path (the directories are resolved by the
 * kernel on use) into out: the file that a write to path replaces. A relative link is taken
 * relative to the link's directory. 0 on success, else an errno (ELOOP, ENAMETOOLONG, ...).
 */
static int resolve(const char *path, char *out, size_t n) {
  if (strlen(path) >= n) return ENAMETOOLONG;
  strcpy(out, path);
  for (int hops = 0;; ++hops) {
    struct stat sb;
    if (lstat(out, &sb) != 0 || !S_ISLNK(sb.st_mode)) return 0; /* the end, or no file yet */
    if (hops >= LINKS_MAX) return ELOOP;
    char link[SLOT_PATH];
    ssize_t k = readlink(out, link, sizeof link - 1);
    if (k < 0) return errno;
    if ((size_t)k >= sizeof link - 1) return ENAMETOOLONG;
    link[k] = '\0';
    if (link[0] == '/' || !strchr(out, '/')) {
      if ((size_t)k >= n) return ENAMETOOLONG;
      strcpy(out, link);
    } else {
      const char *slash = strrchr(out, '/');
      const size_t d = (size_t)(slash - out) + 1;
      if (d + (size_t)k >= n) return ENAMETOOLONG;
      memcpy(out + d, link, (size_t)k + 1);
    }
  }
}

/* What a file is, by identity: device and inode if it exists, else those of its directory and
 * its name. */
typedef struct file_id {
  int exists;
  dev_t dev;
  ino_t ino;
  char name[NAME_MAX + 1];
} file_id;

static int identify(const char *path, file_id *id) {
  char r[SLOT_PATH], dir[SLOT_PATH];
  struct stat sb;
  memset(id, 0, sizeof *id);
  if (!path || !*path || resolve(path, r, sizeof r) != 0) return -1;
  if (stat(r, &sb) == 0) {
    id->exists = 1;
  } else {
    const char *slash = strrchr(r, '/');
    const char *base = slash ? slash + 1 : r;
    if (!*base || strlen(base) > NAME_MAX || !dir_of(r, dir, sizeof dir) || stat(dir, &sb) != 0)
      return -1;
    strcpy(id->name, base);
  }
  id->dev = sb.st_dev;
  id->ino = sb.st_ino;
  return 0;
}

int pneu_file_same(const char *a, const char *b) {
  if (!a || !b) return 0;
  file_id x, y;
  if (identify(a, &x) != 0 || identify(b, &y) != 0) return strcmp(a, b) == 0;
  return x.exists == y.exists && x.dev == y.dev && x.ino == y.ino &&
         strcmp(x.name, y.name) == 0;
}

/* 1 if name is "<anything>.pneudrive-<pid>.XXXXXX" (a temporary file of ours); sets *pid. */
static int stale_name(const char *name, long *pid) {
  const size_t n = strlen(name), t = sizeof tag - 1;
  if (name[0] != '.' || n < 1 + t + 1 + 7 || name[n - 7] != '.') return 0;
  size_t j = n - 7; /* the digits end at j */
  while (j > 0 && isdigit((unsigned char)name[j - 1])) --j;
  if (j == n - 7 || j < t || memcmp(name + j - t, tag, t) != 0) return 0;
  *pid = strtol(name + j, NULL, 10);
  return *pid > 0;
}

/* Remove the temporary files of dead processes in dir (regular files of this user only). */
static void remove_stale(const char *dir) {
  DIR *d = opendir(dir);
  if (!d) return;
  const int dfd = dirfd(d);
  const long self = (long)getpid();
  struct dirent *de;
  while ((de = readdir(d))) {
    long pid;
    struct stat sb;
    if (!stale_name(de->d_name, &pid) || pid == self || pid > INT_MAX) continue;
    if (kill((pid_t)pid, 0) == 0 || errno != ESRCH) continue; /* alive (or not ours to know) */
    if (fstatat(dfd, de->d_name, &sb, AT_SYMLINK_NOFOLLOW) == 0 && S_ISREG(sb.st_mode) &&
        sb.st_uid == geteuid())
      (void)unlinkat(dfd, de->d_name, 0);
  }
  closedir(d);
}

/* The checks before a write: a target that can be replaced, in a writable directory. */
static pneu_status check_target(const char *path, char *target, size_t n, mode_t *mode,
                                int *exists, pneu_error *err) {
  if (!path || !*path) return pneu_error_set(err, PNEU_EINVAL, "cannot write: no output path");
  struct stat sb;
  const size_t plen = strlen(path);
  if (path[plen - 1] == '/' || (stat(path, &sb) == 0 && S_ISDIR(sb.st_mode)))
    return pneu_error_set(err, PNEU_EINVAL, "%s: cannot write: the path names a directory", path);
  int e = resolve(path, target, n);
  if (e) return pneu_error_set(err, PNEU_EIO, "%s: cannot write: %s", path, strerror(e));
  *exists = stat(target, &sb) == 0;
  if (*exists && !S_ISREG(sb.st_mode))
    return pneu_error_set(err, PNEU_EINVAL, "%s: cannot write: it exists and is not a regular file",
                          path);
  *mode = *exists ? (sb.st_mode & 07777) : 0;
  char dir[SLOT_PATH];
  if (!dir_of(target, dir, sizeof dir))
    return pneu_error_set(err, PNEU_EIO, "%s: cannot write: %s", path, strerror(ENAMETOOLONG));
  e = stat(dir, &sb) != 0              ? errno
      : !S_ISDIR(sb.st_mode)           ? ENOTDIR
      : access(dir, W_OK | X_OK) != 0  ? errno
                                       : 0;
  if (e) return pneu_error_set(err, PNEU_EIO, "%s: cannot write: %s: %s", path, dir, strerror(e));
  return PNEU_OK;
}

pneu_status pneu_output_check(const char *path, pneu_error *err) {
  char target[SLOT_PATH];
  mode_t mode;
  int exists;
  pneu_status st = check_target(path, target, sizeof target, &mode, &exists, err);
  if (st == PNEU_OK) pneu_error_clear(err);
  return st;
}

static void slot_release(tmp_slot *s) {
  s->state = SLOT_FREE;
  atomic_signal_fence(memory_order_seq_cst);
}

pneu_status pneu_tmp_create(pneu_tmpfile *t, const char *path, const char *what, int *fd_out,
                            pneu_error *err) {
  t->slot = -1;
  t->tmp = NULL;
  t->path = path;
  if (fd_out) *fd_out = -1;
  char target[SLOT_PATH], dir[SLOT_PATH];
  mode_t mode;
  int exists;
  pneu_status st = check_target(path, target, sizeof target, &mode, &exists, err);
  if (st != PNEU_OK) return st;
  dir_of(target, dir, sizeof dir);
  remove_stale(dir);

  const char *slash = strrchr(target, '/');
  const char *base = slash ? slash + 1 : target;
  pthread_mutex_lock(&slots_lock);
  int k = 0;
  while (k < SLOTS_MAX && slots[k].state != SLOT_FREE) ++k;
  if (k == SLOTS_MAX) {
    pthread_mutex_unlock(&slots_lock);
    return pneu_error_set(err, PNEU_EINVAL, "cannot write %s %s: more than %d files at once", what,
                          path, SLOTS_MAX);
  }
  tmp_slot *s = &slots[k];
  /* at most 200 bytes of the name, so that the temporary name fits NAME_MAX */
  int len = slash ? snprintf(s->tmp, sizeof s->tmp, "%.*s/.%.200s%s%ld.XXXXXX",
                             (int)(slash - target), target, base, tag, (long)getpid())
                  : snprintf(s->tmp, sizeof s->tmp, ".%.200s%s%ld.XXXXXX", base, tag,
                             (long)getpid());
  if (len <= 0 || (size_t)len >= sizeof s->tmp || strlen(path) >= sizeof s->shown) {
    pthread_mutex_unlock(&slots_lock);
    return pneu_error_set(err, PNEU_EINVAL, "cannot write %s %s: %s", what, path,
                          strerror(ENAMETOOLONG));
  }
  strcpy(s->target, target);
  strcpy(s->shown, path);
  s->seq = ++slots_seq;
  atomic_signal_fence(memory_order_seq_cst); /* the name is complete before the handler sees it */
  s->state = SLOT_WRITING;
  pthread_mutex_unlock(&slots_lock);

  int fd = mkstemp(s->tmp);
  if (fd < 0) {
    int e = errno;
    slot_release(s);
    return pneu_error_set(err, PNEU_EIO,
                          "cannot write %s %s: cannot create a temporary file in %s: %s", what,
                          path, dir, strerror(e));
  }
  (void)fchmod(fd, exists ? mode : (0666 & ~current_umask()));
  if (fd_out)
    *fd_out = fd;
  else
    close(fd);
  t->slot = k;
  t->tmp = s->tmp;
  return PNEU_OK;
}

void pneu_tmp_abort(pneu_tmpfile *t) {
  if (!t || t->slot < 0) return;
  unlink(slots[t->slot].tmp);
  slot_release(&slots[t->slot]);
  t->slot = -1;
  t->tmp = NULL;
}

static void sync_dir(const char *path) {
  char dir[SLOT_PATH];
  if (!dir_of(path, dir, sizeof dir)) return;
  int dfd = open(dir, O_RDONLY);
  if (dfd >= 0) {
    (void)fsync(dfd);
    close(dfd);
  }
}

pneu_status pneu_tmp_commit(pneu_tmpfile *t, const char *what, pneu_error *err) {
  tmp_slot *s = &slots[t->slot];
  const char *step = "sync";
  errno = 0;
  int fd = open(s->tmp, O_RDONLY);
  if (fd < 0) goto fail;
  if (fsync(fd) != 0) {
    int e = errno;
    close(fd);
    errno = e;
    goto fail;
  }
  close(fd);
  if (staging) { /* pneu_output_commit renames it */
    s->state = SLOT_STAGED;
    t->slot = -1;
    t->tmp = NULL;
    return PNEU_OK;
  }
  step = "rename the temporary file onto";
  errno = 0;
  if (rename(s->tmp, s->target) != 0) goto fail;
  slot_release(s);
  sync_dir(s->target);
  t->slot = -1;
  t->tmp = NULL;
  return PNEU_OK;
fail: {
  int e = errno ? errno : EIO;
  pneu_tmp_abort(t);
  return pneu_error_set(err, PNEU_EIO, "cannot %s %s %s: %s", step, what, t->path, strerror(e));
}
}

/* ---- transactions ------------------------------------------------------------------------ */

void pneu_output_begin(void) { staging = 1; }

/* The staged slots in creation order, into order[]; their count. */
static int staged(int *order) {
  int n = 0;
  for (int k = 0; k < SLOTS_MAX; ++k)
    if (slots[k].state == SLOT_STAGED) {
      int j = n++;
      while (j > 0 && slots[order[j - 1]].seq > slots[k].seq) {
        order[j] = order[j - 1];
        --j;
      }
      order[j] = k;
    }
  return n;
}

/* Append text to buf (size n) as far as it fits. */
static void append(char *buf, size_t n, const char *text) {
  const size_t used = strlen(buf);
  if (used + 1 < n) snprintf(buf + used, n - used, "%s", text);
}

pneu_status pneu_output_commit(pneu_error *err) {
  staging = 0;
  int order[SLOTS_MAX];
  const int n = staged(order);
  for (int i = 0; i < n; ++i) {
    tmp_slot *s = &slots[order[i]];
    if (rename(s->tmp, s->target) == 0) {
      slot_release(s);
      sync_dir(s->target);
      continue;
    }
    /* a rename failed: the earlier ones are done, this and the later ones are not */
    const int e = errno;
    char done[512] = "", left[512] = "";
    for (int j = 0; j < n; ++j) {
      char *list = j < i ? done : left;
      append(list, sizeof done, *list ? ", " : "");
      append(list, sizeof done, slots[order[j]].shown);
    }
    pneu_error_set(err, PNEU_EIO, "cannot rename the temporary file onto %s: %s; %s%s%sleft as %s: %s",
                   s->shown, strerror(e), *done ? "already replaced: " : "", done,
                   *done ? "; " : "", n - i > 1 ? "they were" : "it was", left);
    for (int j = i; j < n; ++j) {
      unlink(slots[order[j]].tmp);
      slot_release(&slots[order[j]]);
    }
    return PNEU_EIO;
  }
  pneu_error_clear(err);
  return PNEU_OK;
}

void pneu_output_abort(void) {
  staging = 0;
  for (int k = 0; k < SLOTS_MAX; ++k)
    if (slots[k].state != SLOT_FREE) {
      unlink(slots[k].tmp);
      slot_release(&slots[k]);
    }
}

int pneu_output_remove_temporaries(void) {
  int n = 0;
  for (int k = 0; k < SLOTS_MAX; ++k)
    if (slots[k].state != SLOT_FREE) {
      if (unlink(slots[k].tmp) == 0) ++n;
      slots[k].state = SLOT_FREE;
    }
  return n;
}

/* ---- one file from a FILE* writer -------------------------------------------------------- */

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
  errno = 0;
  st = write(f, ctx, err);
  const int write_errno = errno;
  if (st != PNEU_OK && ferror(f)) /* the output failed (not, say, an input the writer read) */
    st = pneu_error_set(err, PNEU_EIO, "cannot write %s: %s", path,
                        strerror(write_errno ? write_errno : EIO));
  if (st == PNEU_OK && (fflush(f) != 0 || ferror(f))) {
    int e = errno ? errno : EIO;
    st = pneu_error_set(err, PNEU_EIO, "cannot write %s: %s", path, strerror(e));
  }
  errno = 0;
  if (st == PNEU_OK && fsync(fileno(f)) != 0) {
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
