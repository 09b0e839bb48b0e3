/* The output files of a command, the same for every command (cli.h):
 *   - before any work: no two outputs and no output and input are one file (by device and
 *     inode, symbolic links and ".." resolved: pneu_file_same), and each output can be written;
 *   - the writes form one transaction (pneu_output_begin): every output is written to its
 *     temporary file first and all are renamed only once all succeeded; the "wrote" lines are
 *     printed after the commit;
 *   - SIGINT, SIGTERM and SIGHUP remove the temporary files (one line on stderr) and end the
 *     process by the signal as before. */
#define _POSIX_C_SOURCE 200809L /* sigaction */
#include <signal.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include "cli.h"
#include "pneudrive/output.h"

int cli_same_file(const char *a, const char *b) { return pneu_file_same(a, b); }

int cli_output_writable(const char *path) {
  pneu_error err;
  if (pneu_output_check(path, &err) == PNEU_OK) return 1;
  cli_error("%s", err.message);
  return 0;
}

int cli_check_outputs(const char *cmd, const char *const *ins, int nin, const char *const *outs,
                      int nout) {
  for (int x = 0; x < nout; ++x)
    for (int y = x + 1; y < nout; ++y) {
      if (!outs[x] || !outs[y] || !pneu_file_same(outs[x], outs[y])) continue;
      if (strcmp(outs[x], outs[y]) == 0)
        cli_error("%s: %s is given for two outputs", cmd, outs[x]);
      else
        cli_error("%s: %s and %s are one file, given for two outputs", cmd, outs[x], outs[y]);
      return CLI_FAIL; /* issue 11: bad input (one file for two outputs) exits 1 */
    }
  for (int k = 0; k < nout; ++k)
    for (int i = 0; outs[k] && i < nin; ++i) {
      if (!ins[i] || !pneu_file_same(outs[k], ins[i])) continue;
      if (strcmp(outs[k], ins[i]) == 0)
        cli_error("%s: output file is the input file; refusing to overwrite it", outs[k]);
      else
        cli_error("%s: output file is the input file %s; refusing to overwrite it", outs[k],
                  ins[i]);
      return CLI_FAIL;
    }
  for (int k = 0; k < nout; ++k)
    if (outs[k] && !cli_output_writable(outs[k])) return CLI_FAIL;
  return CLI_OK;
}

/* ---- the transaction --------------------------------------------------------------------- */

enum { NOTES_MAX = 16 };
static char notes[NOTES_MAX][600];
static int nnotes;

void cli_out_begin(void) {
  nnotes = 0;
  pneu_output_begin();
}

void cli_out_note(const char *fmt, ...) {
  if (nnotes >= NOTES_MAX) return;
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(notes[nnotes++], sizeof notes[0], fmt, ap);
  va_end(ap);
}

int cli_out_end(int rc) {
  if (rc != CLI_OK) {
    pneu_output_abort();
    return rc;
  }
  pneu_error err;
  if (pneu_output_commit(&err) != PNEU_OK) {
    cli_error("%s", err.message);
    return CLI_FAIL;
  }
  for (int i = 0; i < nnotes; ++i) puts(notes[i]);
  nnotes = 0;
  return CLI_OK;
}

/* ---- signals ----------------------------------------------------------------------------- */

/* Append s to buf at *n (async-signal-safe: no stdio). */
static void put_text(char *buf, size_t size, size_t *n, const char *s) {
  while (*s && *n + 1 < size) buf[(*n)++] = *s++;
}

static volatile sig_atomic_t line_open; /* cli_stderr_line_open */

void cli_stderr_line_open(int open) { line_open = open; }

static void on_signal(int sig) {
  const int removed = pneu_output_remove_temporaries();
  char msg[200], num[16];
  size_t n = 0, k = 0;
  if (line_open) msg[n++] = '\n'; /* after a progress line: the message on a line of its own */
  int v = removed;
  do num[k++] = (char)('0' + v % 10); while ((v /= 10) > 0 && k < sizeof num);
  char digits[16];
  for (size_t i = 0; i < k; ++i) digits[i] = num[k - 1 - i];
  digits[k] = '\0';
  put_text(msg, sizeof msg, &n, "pneudrive: interrupted by ");
  put_text(msg, sizeof msg, &n,
           sig == SIGINT ? "SIGINT" : sig == SIGTERM ? "SIGTERM" : sig == SIGHUP ? "SIGHUP" : "a signal");
  if (removed) {
    put_text(msg, sizeof msg, &n, "; removed ");
    put_text(msg, sizeof msg, &n, digits);
    put_text(msg, sizeof msg, &n, removed == 1 ? " temporary file" : " temporary files");
    put_text(msg, sizeof msg, &n, ", the outputs not yet replaced are as they were");
  }
  msg[n++] = '\n';
  ssize_t w = write(STDERR_FILENO, msg, n);
  (void)w;
  signal(sig, SIG_DFL);
  raise(sig); /* delivered when the handler returns: the process ends by the signal */
}

void cli_signals_install(void) {
  static const int sigs[] = {SIGINT, SIGTERM, SIGHUP};
  for (size_t i = 0; i < sizeof sigs / sizeof sigs[0]; ++i) {
    struct sigaction old, sa;
    if (sigaction(sigs[i], NULL, &old) != 0 || old.sa_handler == SIG_IGN) continue; /* nohup */
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigfillset(&sa.sa_mask); /* one handler at a time */
    sigaction(sigs[i], &sa, NULL);
  }
}

const char *cli_file_name(const char *path) {
  const char *slash = strrchr(path, '/');
  return slash && slash[1] ? slash + 1 : path;
}
