/* pneudrive: command-line entry point and subcommand dispatch. */
#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"

static const char usage[] =
    "usage: pneudrive <command> [options]\n"
    "\n"
    "Simulate, analyse and tune automated pneumatic positioning drives.\n"
    "\n"
    "commands:\n"
    "  run CONFIG      simulate one positioning cycle and write its trace\n"
    "  check CONFIG    validate a parameter file (no simulation)\n"
    "  params          list every parameter: key, default, unit, range, symbol\n"
    "  plot RESULT.csv draw a trace written by run -o as a Fig. 6-style figure\n"
    "  fit CONFIG      identify unknown coefficients from targets or a measured trace\n"
    "  tune CONFIG     switching points for the shortest cycle at the required accuracy\n"
    "  optimal CONFIG  the time-optimal bang-bang command AFE beside the tuned trapezoid ABCDE\n"
    "  sweep CONFIG    one cycle at every point of a parameter grid, in parallel, as CSV\n"
    "  bench CONFIG... time cycles and measure accuracy against a tight reference\n"
    "  convert OLD -o NEW  rewrite a parameter file with its netlist written out\n"
    "  graph CONFIG    draw the circuit CONFIG builds (-o FILE.svg, .png or .dot)\n"
    "  robust CONFIG   the cycle over disturbed drives: statistics, worst cases, sensitivity\n"
    "  fmu CONFIG      export the drive as an FMU (FMI 3.0 or 2.0, -o DRIVE.fmu)\n"
    "  plant CONFIG    serve the drive as a Modbus TCP plant for a PLC (docs/plant.md)\n"
    "  report CONFIG   a design report in one file: parameters, schematic, Fig. 6, stages,\n"
    "                  studies (-o REPORT.html or .pdf)\n"
    "\n"
    "  pneudrive <command> --help   shows the options of a command, with an example\n"
    "  pneudrive --version          prints the version\n"
    "\n"
    "example:\n"
    "  pneudrive run examples/paper.json -o out/paper.csv\n";

typedef struct command {
  const char *name;
  int (*fn)(int, char **);
} command;

/* run, check, params and convert are the program's own (the core library suffices); the others
 * are in the module the program opens when they are used (cli/lazy.c): fn NULL. */
static const command commands[] = {
    {"run", cli_run},         {"check", cli_check}, {"params", cli_params},
    {"plot", NULL},           {"bench", NULL},      {"fit", NULL},
    {"tune", NULL},           {"optimal", NULL},    {"sweep", NULL},
    {"convert", cli_convert}, {"graph", NULL},      {"robust", NULL},
    {"fmu", NULL},            {"plant", NULL},      {"report", NULL},
};

/* One line whatever the message quotes: a file name or option value with a newline, a control
 * character or bytes that are not UTF-8 is shown escaped (\n, \xNN; pneu_text_escape). The
 * library's messages are escaped already; escaping again changes nothing. */
void cli_error(const char *fmt, ...) {
  char msg[8192], shown[4 * sizeof msg];
  va_list ap;
  va_start(ap, fmt);
  int n = vsnprintf(msg, sizeof msg, fmt, ap);
  va_end(ap);
  if (n < 0) snprintf(msg, sizeof msg, "(unprintable message)");
  size_t len = strlen(msg);
  pneu_text_escape(msg, len, shown, sizeof shown);
  char rank[32] = ""; /* under mpirun, the ranks but the first say who they are */
  if (cli_mpi_rank() > 0) snprintf(rank, sizeof rank, "rank %d: ", cli_mpi_rank());
  fprintf(stderr, "pneudrive: %s%s%s\n", rank, shown, n >= 0 && (size_t)n > len ? "..." : "");
}

int cli_opt(int argc, char **argv, int *i, const char *name, const char *short_name,
            const char **value, int *missing) {
  const char *a = argv[*i];
  size_t n = strlen(name);
  *missing = 0;
  if (strncmp(a, name, n) == 0 && a[n] == '=') {
    *value = a + n + 1;
    return 1;
  }
  if (strcmp(a, name) == 0 || (short_name && strcmp(a, short_name) == 0)) {
    if (*i + 1 >= argc) {
      *missing = 1;
      return 1;
    }
    *value = argv[++*i];
    return 1;
  }
  return 0;
}

int cli_number(const char *text, double *out) {
  char *end;
  double v = strtod(text, &end);
  if (end == text || *end != '\0' || !(v > 0) || v > 1e300) return 1;
  *out = v;
  return 0;
}

/* The option a --set text stands for, if c made it from one (cli_set_slot), else NULL. */
static const char *slot_flag(const cli_args *c, const char *set) {
  for (int k = 0; c && k < CLI_MAX_SLOTS; ++k)
    if (((c->slots_used >> k) & 1u) && set == c->slot_text[k]) return c->slot_flag[k];
  return NULL;
}

static int load(pneu_params *p, const char *config, const char *const *sets, int nsets,
                const cli_args *c) {
  pneu_error err;
  pneu_params_default(p);
  if (pneu_params_load_file(p, config, &err)) {
    cli_error("%s", err.message);
    return CLI_FAIL;
  }
  for (int i = 0; i < nsets; ++i)
    if (pneu_params_set(p, sets[i], &err)) {
      const char *flag = slot_flag(c, sets[i]);
      char head[160];
      const char *eq = strchr(sets[i], '=');
      const int n = snprintf(head, sizeof head, "--set %.*s", eq ? (int)(eq - sets[i]) : 0, sets[i]);
      if (flag && n > 0 && (size_t)n < sizeof head && strncmp(err.message, head, (size_t)n) == 0)
        cli_error("%s%s", flag, err.message + n); /* "--rtol: 1e-15 is out of range ..." */
      else
        cli_error("%s", err.message);
      return CLI_FAIL;
    }
  if (pneu_params_validate(p, &err)) {
    cli_error("%s%s", nsets ? "after --set: " : "", err.message);
    return CLI_FAIL;
  }
  return CLI_OK;
}

int cli_load(pneu_params *p, const char *config, const char *const *sets, int nsets) {
  return load(p, config, sets, nsets, NULL);
}

int cli_load_args(pneu_params *p, const cli_args *c) {
  return load(p, c->config, c->sets, c->nsets, c);
}

/*
 * Standard output is checked once, for every command, when it ends (issue 21): the commands
 * print with stdio, and a failed or short write (a full disk, /dev/full, a pipe whose reader is
 * gone while SIGPIPE is ignored) sets the stream's error flag. Flushing and closing it here
 * fails again with the cause, since the unwritten bytes stay buffered; the one line names the
 * output and the cause, and the exit status becomes 1. A command that failed already has said
 * why (its status stays). With SIGPIPE at its default, `| head` ends the process by the signal
 * as usual. A standard output closed by the shell (>&-) that nothing was written to is no error.
 */
static int stdout_errno; /* cli_stdout_cause */

void cli_stdout_cause(int e) {
  if (!stdout_errno) stdout_errno = e;
}

static int stdout_end(const char *cmd, int rc) {
  errno = 0;
  const int lost = ferror(stdout) != 0;
  int e = fflush(stdout) != 0 ? errno : 0;
  if (lost && !e) { /* the failed bytes were dropped: one more try shows the cause */
    clearerr(stdout);
    e = fflush(stdout) != 0 ? errno : 0;
    /* nothing was left to flush (the failed write emptied the buffer): write one byte more,
     * the output being incomplete anyway */
    if (!e && (fputc('\n', stdout) == EOF || fflush(stdout) != 0)) e = errno;
  }
  const int close_failed = fclose(stdout) != 0;
  if (!e && close_failed && errno != EBADF) e = errno; /* a file system that reports at close */
  if (!e && lost) e = stdout_errno;
  if (!lost && !e) return rc;
  if (rc == CLI_OK)
    cli_error("%s%scannot write standard output: %s", cmd ? cmd : "", cmd ? ": " : "",
              e ? strerror(e) : "a write failed, the output is incomplete");
  return rc == CLI_OK ? CLI_FAIL : rc;
}

static int dispatch(int argc, char **argv) {
  if (argc < 2) {
    fputs(usage, stderr);
    return CLI_USAGE;
  }
  if (strcmp(argv[1], "--help") == 0 || strcmp(argv[1], "-h") == 0 || strcmp(argv[1], "help") == 0) {
    fputs(usage, stdout);
    return CLI_OK;
  }
  if (strcmp(argv[1], "--version") == 0) {
    printf("pneudrive %s\n", PNEUDRIVE_VERSION_STRING);
    return CLI_OK;
  }
  cli_signals_install();
  if (cli_load_types()) return CLI_FAIL;
  cli_mpi_init(&argc, &argv);
  if (cli_mpi_size() > 1 && strcmp(argv[1], "robust") != 0 && strcmp(argv[1], "sweep") != 0) {
    if (cli_mpi_rank() == 0)
      cli_error("%s does not split across MPI ranks (robust and sweep do); run it without mpirun",
                argv[1]);
    cli_mpi_finalize();
    return CLI_USAGE;
  }
  for (size_t i = 0; i < sizeof commands / sizeof commands[0]; ++i)
    if (strcmp(argv[1], commands[i].name) == 0) {
      const int rc = commands[i].fn ? commands[i].fn(argc - 1, argv + 1)
                                    : cli_command(argv[1], argc - 1, argv + 1);
      cli_mpi_finalize();
      return rc;
    }
  cli_mpi_finalize();
  cli_error("unknown command \"%s\" (try pneudrive --help)", argv[1]);
  return CLI_USAGE;
}

int main(int argc, char **argv) {
  const int known = argc >= 2 && argv[1][0] != '-' && strcmp(argv[1], "help") != 0;
  return stdout_end(known ? argv[1] : NULL, dispatch(argc, argv));
}
