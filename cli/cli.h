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

/** Load defaults, then CONFIG, then each --set, then validate. Prints the error; returns 0/1. */
int cli_load(pneu_params *p, const char *config, const char *const *sets, int nsets);

#endif
