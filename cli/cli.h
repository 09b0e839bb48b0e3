/* The pneudrive command: shared helpers of the subcommands. Exit status: 0 success, 1 input or
 * simulation error, 2 usage error. */
#ifndef PNEU_CLI_H
#define PNEU_CLI_H

#include <stdio.h>

#include "pneudrive/pneudrive.h"

enum { CLI_OK = 0, CLI_FAIL = 1, CLI_USAGE = 2 };

/** Subcommands: argv[0] is the subcommand name. */
int cli_run(int argc, char **argv);
int cli_check(int argc, char **argv);
int cli_params(int argc, char **argv);
int cli_plot(int argc, char **argv);
int cli_bench(int argc, char **argv);
int cli_fit(int argc, char **argv);
int cli_tune(int argc, char **argv);

/* Shared by run and plot (cli/cmd_plot.c). */
/** Check a --plot file name (extension) and a --plot-size "WxH" (may be NULL); prints the usage
 * error and returns nonzero if bad; fills opt if not NULL. */
int cli_plot_check(const char *path, const char *size, pneu_plot_options *opt);
/** Draw the figure; prints the error or "wrote ..." (unless quiet); returns 0 or CLI_FAIL. */
int cli_plot_write(const pneu_trace *tr, const pneu_report *rep, const char *path,
                   const char *size, const char *title, int quiet);
/** Print the five-stage report as an aligned table (res may be NULL). */
void cli_print_report(const pneu_report *rep, const pneu_result *res);

/** Print "pneudrive: <msg>" on stderr. */
void cli_error(const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 1, 2)))
#endif
    ;

/**
 * Option scanner: recognises "--name value", "--name=value" and "-n value".
 * Returns 1 and sets *value if argv[*i] is option `name` (or `short_name`, may be NULL) taking
 * a value; advances *i past the value. Sets *missing if the value is absent.
 */
int cli_opt(int argc, char **argv, int *i, const char *name, const char *short_name,
            const char **value, int *missing);

/** Parse a positive finite number; returns 0 on success. */
int cli_number(const char *text, double *out);

struct pneu_fit_free;
/** --free KEY:LO:HI of fit and tune: parse into fr[*nfree] and count it; returns a CLI code. */
int cli_free_option(const char *cmd, const char *value, struct pneu_fit_free *fr, int *nfree);
/** An integer option in [lo, hi]; returns a CLI code (usage error with a message). */
int cli_count_option(const char *name, const char *value, int lo, int hi, int *out);
/** Progress lines of a search: one per improvement of the best value. */
typedef struct cli_progress_state {
  int quiet;
  double best;
  const struct pneu_fit_free *fr;
  const char *what; /* "cost", "t_stop [s]" */
} cli_progress_state;
/** A pneu_fit_progress_fn printing cli_progress_state's lines. */
void cli_progress(void *user, int eval, double value, double best, const double *x, int n);

/** Write a complete parameter file atomically and say so; returns a CLI code. */
int cli_write_params_file(const char *path, const pneu_params *p);

/** Load defaults, then CONFIG, then each --set, then validate. Prints the error; returns 0/1. */
int cli_load(pneu_params *p, const char *config, const char *const *sets, int nsets);

#endif
