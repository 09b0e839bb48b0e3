/*
 * Private: atomic output files for writers that are handed a file *name* (PLplot, matio) or a
 * FILE* (JSON). The data go to a temporary file "<dir>/.<base>.XXXXXX" created with mkstemp()
 * in the target's directory; on success it is synced and renamed over the target, on failure it
 * is removed, so a reader never sees a partial file and an existing target is never clobbered
 * by a failed write.
 */
#ifndef PNEU_IO_OUTFILE_H
#define PNEU_IO_OUTFILE_H

#include "pneudrive/status.h"

typedef struct pneu_tmpfile {
  char *tmp;        /* temporary file name (owned) */
  const char *path; /* target (borrowed) */
} pneu_tmpfile;

/*
 * Check the target path (not empty, not a directory, not an existing non-regular file) and
 * create the temporary file (mode of the file it will replace, else 0666 & ~umask). If fd is
 * not NULL the open descriptor is returned in *fd (the caller closes it), else it is closed.
 * `what` names the kind of file in messages ("plot", "MAT file").
 */
pneu_status pneu_tmp_create(pneu_tmpfile *t, const char *path, const char *what, int *fd,
                            pneu_error *err);

/* fsync the (closed) temporary file, rename it onto the target, sync the directory. On
 * failure the temporary file is removed. Frees t in every case. */
pneu_status pneu_tmp_commit(pneu_tmpfile *t, const char *what, pneu_error *err);

/* Remove the temporary file and free t (no-op on a zeroed t). */
void pneu_tmp_abort(pneu_tmpfile *t);

#endif
