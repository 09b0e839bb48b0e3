/* The pneudrive command: shared helpers of the subcommands. Exit status: 0 success, 1 input or
 * simulation error, 2 usage error, 3 `run` ended before the carriage stopped (its outputs are
 * written: the run itself did not fail, the cycle did not end in time). */
#ifndef PNEU_CLI_H
#define PNEU_CLI_H

#include <stdio.h>

#include "pneudrive/pneudrive.h"

enum { CLI_OK = 0, CLI_FAIL = 1, CLI_USAGE = 2, CLI_NOT_STOPPED = 3 };

/** Subcommands: argv[0] is the subcommand name. */
int cli_run(int argc, char **argv);
int cli_check(int argc, char **argv);
int cli_params(int argc, char **argv);
int cli_plot(int argc, char **argv);
int cli_bench(int argc, char **argv);
int cli_fit(int argc, char **argv);
int cli_tune(int argc, char **argv);
int cli_optimal(int argc, char **argv);
int cli_sweep(int argc, char **argv);
int cli_convert(int argc, char **argv);
int cli_graph(int argc, char **argv);
int cli_robust(int argc, char **argv);
int cli_fmu(int argc, char **argv);
int cli_plant(int argc, char **argv);
int cli_report(int argc, char **argv);

/* A study's JSON results (the --json of tune, fit, robust, optimal, sweep) as rows of a dotted
 * key path and a value (cli/studies.c): row(ctx, key, value) for each of at most max_rows rows
 * (row may be NULL with max_rows 0: a check that the text is JSON). Returns the number of rows,
 * -1 if the text is not JSON. */
typedef void (*cli_study_row_fn)(void *ctx, const char *key, const char *value);
int cli_study_rows(const char *text, size_t len, int max_rows, cli_study_row_fn row, void *ctx);

/* The commands above the core (cli/lazy.c): the program links the core library only and opens
 * the module pneudrive-commands.so (cli/commands.c) when a command or an output needs a layer
 * above it. */
struct cli_units; /* the unit set of the outputs, below */
typedef struct cli_command_entry {
  const char *name;
  int (*fn)(int, char **);
} cli_command_entry;
#define CLI_COMMANDS_VERSION 2
typedef struct cli_commands_api {
  int version; /* CLI_COMMANDS_VERSION */
  int ncommands;
  const cli_command_entry *command;
  int (*plot_check)(const char *path, const char *size, pneu_plot_options *opt);
  int (*plot_write)(const pneu_trace *tr, const pneu_report *rep, const char *path,
                    const char *size, const char *title, int quiet, const struct cli_units *cu);
  pneu_status (*write_mat)(const pneu_trace *tr, const pneu_params *p, const char *path,
                           int units, int gauge, double p_atm, pneu_error *err);
  int (*free_option)(const char *cmd, const char *option, const char *value, pneu_fit_free *fr,
                     int *nfree);
  void (*mpi_init)(int *argc, char ***argv);
  void (*mpi_finalize)(void);
  int (*mpi_rank)(void);
  int (*mpi_size)(void);
} cli_commands_api;
/** Load the component types of the shared modules PNEUDRIVE_TYPES names (':'-separated paths;
 * each registers its types from a constructor: docs/extending.md); a CLI code, the error
 * printed. */
int cli_load_types(void);
/** Run the module's command `name` (loading the module; prints why if it cannot). */
int cli_command(const char *name, int argc, char **argv);
/** pneu_trace_write_mat_units through the module, in the unit set `units` (pneu_unit_set; gauge
 * pressures by p's sim.pressure_reference, relative to its gas.p_atm). */
pneu_status cli_trace_write_mat(const pneu_trace *tr, const pneu_params *p, const char *path,
                                int units, pneu_error *err);
/** A module file beside this program (the build tree), where it is installed relative to the
 * program, or in the configured install directory: 0 and its path, else -1. */
int cli_find_module(const char *file, char *path, size_t size);

/* Shared by run and plot (cli/cmd_plot.c). */
/** Draw the figure, its axes in the unit set cu (NULL: the figure's own, as PNEU_UNITS_SI);
 * prints the error, or notes "wrote ..." (unless quiet) for cli_out_end; returns 0 or
 * CLI_FAIL. */
int cli_plot_write(const pneu_trace *tr, const pneu_report *rep, const char *path,
                   const char *size, const char *title, int quiet, const struct cli_units *cu);
/** Print the five-stage report as an aligned table (res may be NULL); pressures in bar absolute,
 * or gauge if cu (may be NULL) is an engineering set with a gauge reference. */
void cli_print_report(const pneu_report *rep, const pneu_result *res, const struct cli_units *cu);

/** Why a write to standard output failed (errno e), for a command that learnt it from a writer
 * that stopped at the failure: the check of standard output at exit (main.c) names it when the
 * stream no longer holds the unwritten bytes to show it again. */
void cli_stdout_cause(int e);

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

/* Argument parsing shared by the subcommands (cli/options.c). */
enum { CLI_NEXT = -1 }; /* "not an option of mine": a parser rule's answer besides a CLI code */
/** The options a command takes from the common set (cli_args.accept). */
enum {
  CLI_ARG_QUIET = 1,  /* -q, --quiet */
  CLI_ARG_OUTPUT = 2, /* -o, --output FILE */
  CLI_ARG_SET = 4,    /* --set KEY=VALUE, repeatable */
  CLI_ARG_FREE = 8,   /* --free KEY:LO:HI, repeatable; cli_args.fr must be set */
  CLI_ARG_PLOT = 16,  /* --plot FILE, --plot-size WxH */
  CLI_ARG_REPORT = 32 /* --report */
};
enum { CLI_MAX_SETS = 256, CLI_MAX_SLOTS = 8 };

typedef struct cli_args cli_args;
/** A command's own options: CLI_NEXT if argv[*i] is none of them, else a CLI code (errors
 * printed); may advance *i and set *missing like cli_opt. Positional arguments reach it too. */
typedef int (*cli_own_fn)(cli_args *c, int argc, char **argv, int *i, int *missing);

struct cli_args {
  /* set by the command */
  const char *cmd;  /* "fit": names the command in every message */
  const char *help; /* printed by -h, --help */
  unsigned accept;  /* CLI_ARG_* */
  cli_own_fn own;   /* may be NULL */
  void *user;       /* the command's own option state, for own */
  struct pneu_fit_free *fr; /* PNEU_FIT_MAX_FREE slots, for CLI_ARG_FREE */
  /* filled by cli_parse_args */
  int help_shown; /* the help was printed: the command is done, exit status 0 */
  int quiet, report, nfree, nsets;
  const char *config; /* the one positional argument unless own takes them */
  const char *output, *plot, *plot_size;
  const char *sets[CLI_MAX_SETS + CLI_MAX_SLOTS];
  char slot_text[CLI_MAX_SLOTS][96]; /* the --set texts of cli_set_slot */
  const char *slot_flag[CLI_MAX_SLOTS]; /* the option each slot stands for ("--rtol"), if set:
                                         * cli_load_args names it in an error */
  unsigned slots_used;
};

/**
 * Parse argv[1..] into c: -h/--help, the common options c->accept names, then c->own's, then
 * one positional CONFIG. An unknown option, a second positional or an option without its value
 * is a usage error. Prints the errors; returns a CLI code. On success check c->help_shown.
 */
int cli_parse_args(cli_args *c, int argc, char **argv);
/** "--name value" into *dst (left alone if the value is missing); 1 if argv[*i] is --name. */
int cli_str_opt(int argc, char **argv, int *i, const char *name, const char **dst, int *missing);
/** A flag without a value: sets *flag to 1 and returns 1 if argv[i] is name, else 0. */
int cli_flag_opt(char **argv, int i, const char *name, int *flag);
/** Add --set KEY=VALUE text; returns a CLI code (usage error past CLI_MAX_SETS). */
int cli_add_set(cli_args *c, const char *text);
/**
 * An option that stands for --set key=value (run --t-end S is --set sim.t_end=S). Each slot
 * (< CLI_MAX_SLOTS) holds one key, so a repeated option overrides the earlier one, as a
 * repeated --set does. Returns a CLI code.
 */
int cli_set_slot(cli_args *c, int slot, const char *key, const char *value);

/** A parameter range KEY:LO:HI (fit's and tune's --free, sweep's --vary without :N): parse
 * into fr[*nfree] and count it; errors name the option. Returns a CLI code. */
int cli_free_option(const char *cmd, const char *option, const char *value,
                    struct pneu_fit_free *fr, int *nfree);
/** A range to be read once the file is loaded: one whose key the parameter table does not know
 * but an instance of the file's netlist may (netlist.NAME.KEY, pneu_param_lookup), or a
 * pressure that may be gauge (its bounds read as the file reads its values: its p_atm and
 * sim.pressure_reference); st the static parse's status (key its parsed key if PNEU_OK). 1 and
 * the whole text kept in key (size: the key field's) to be parsed then (cli_resolve_free,
 * cli_resolve_disturb: a key with a ':' is such a text), else 0 (a static error stands). */
int cli_defer_range(const char *text, pneu_status st, char *key, size_t size);
/** The deferred ranges of fr[0..n) parsed in p (the loaded file): a CLI code, the error naming
 * option. */
int cli_resolve_free(const char *option, const pneu_params *p, struct pneu_fit_free *fr, int n);
/** The same for --disturb (dist[0..nd)). */
int cli_resolve_disturb(const pneu_params *p, pneu_disturbance *dist, int nd);
/** The SI unit of a parsed range's parameter. */
const char *cli_range_unit(const struct pneu_fit_free *r);
/** An integer option in [lo, hi]; returns a CLI code (usage error with a message). */
int cli_count_option(const char *name, const char *value, int lo, int hi, int *out);
/** --starts N and --max-evals N of fit and tune: CLI_NEXT if argv[*i] is neither, else a CLI
 * code (a cli_own_fn rule). */
int cli_search_opt(int argc, char **argv, int *i, int *missing, int *starts, int *max_evals);
/** --accuracy DL of tune and sweep (a positive length, units allowed) into *accuracy: CLI_NEXT
 * if argv[*i] is not it, else a CLI code (a cli_own_fn rule). */
int cli_accuracy_opt(int argc, char **argv, int *i, int *missing, double *accuracy);
/** --margin M: the distance [m] the tuned stop must keep inside the band ±ΔL (>= 0, units
 * allowed); CLI_NEXT if argv[*i] is not it, else a CLI code. */
int cli_margin_opt(int argc, char **argv, int *i, int *missing, double *margin);
/** 1 and "on its upper bound 355 mm of --free: ..." in buf if x lies within 1e-3 of the width
 * of one of fr's bounds (the value in the key's display unit), else 0 and "". */
int cli_at_bound(const struct pneu_fit_free *fr, double x, char *buf, size_t size);
/** The sample design of robust and tune --disturb: --disturb KEY:LO:HI[:...] appended to
 * dist[*nd] (at most PNEU_FIT_MAX_FREE, no key twice), --method DESIGN and --seed S (a
 * non-negative 64-bit integer). CLI_NEXT if argv[*i] is none of them, else a CLI code. */
int cli_design_opt(int argc, char **argv, int *i, int *missing, const char *cmd,
                   pneu_disturbance *dist, int *nd, pneu_design *design, uint64_t *seed);
/** Progress lines of a search: one per improvement of the best value. */
typedef struct cli_progress_state {
  int quiet;
  double best;
  const struct pneu_fit_free *fr;
  const char *what; /* "cost", "t_stop [s]" */
  struct cli_meter *meter; /* the progress line (may be NULL) */
  size_t total;     /* evaluations at most (starts x max_evals) */
} cli_progress_state;
/* The progress line of long runs (cli/progress.c): on stderr, on a terminal only, never with
 * -q or on an MPI rank but the first; redrawn at most five times a second. */
typedef struct cli_meter {
  int on, shown;
  const char *what;  /* "robust: samples" */
  double t0, last;   /* [s] monotonic */
} cli_meter;
/** Seconds on the monotonic clock. */
double cli_now_s(void);
void cli_meter_start(cli_meter *m, const char *what, int quiet);
/** done of total, the rate and the time left. */
void cli_meter_update(cli_meter *m, size_t done, size_t total);
/** Clear the line (before other output and at the end). */
void cli_meter_clear(cli_meter *m);
/** A pneu_sweep_progress_fn; user is the cli_meter (called under the sweep's lock). */
void cli_meter_sweep(void *user, size_t done, size_t total);

/* Runs across MPI ranks (cli/mpi.c; without the build feature: one rank). */
/** Start MPI when launched by mpirun (its environment), else nothing. */
void cli_mpi_init(int *argc, char ***argv);
/** End MPI (at exit). */
void cli_mpi_finalize(void);
int cli_mpi_rank(void);
int cli_mpi_size(void);
/** This rank's share [*first, *first + *count) of n items (contiguous, in rank order). */
void cli_mpi_share(size_t n, size_t *first, size_t *count);
/**
 * Gather every rank's share of items[0 .. n) (each `size` bytes, as cli_mpi_share gave them)
 * onto rank 0, after every rank reports its local CLI code rc: if any rank failed, every rank
 * returns CLI_FAIL (rank 0 says which rank failed unless it failed itself). One rank: returns
 * rc. Ranks but the first write nothing: the command returns after it on them.
 */
int cli_mpi_gather(void *items, size_t n, size_t size, int rc);
/** One study's run on this rank's share [first, first + count) of its n items (robust's
 * samples, sweep's points), with the progress callback to pass on. */
typedef pneu_status (*cli_share_fn)(void *user, size_t first, size_t count,
                                    pneu_sweep_progress_fn progress, void *progress_user,
                                    pneu_sweep_point *pt, pneu_error *err);
/** Run a study across the MPI ranks with a progress meter ("what": its label) and gather the
 * items pt[0 .. n) on rank 0 (cli_mpi_gather's rule); *seconds the wall time of it all. A
 * failure is said once. Returns a CLI code; ranks but the first return after it. */
int cli_run_shared(const char *what, int quiet, size_t n, pneu_sweep_point *pt,
                   cli_share_fn run, void *user, double *seconds);

/* The unit set of the outputs (cli/units.c): --units si|engineering, for run and the studies. */
/** The unit set a command's outputs are in, and its gauge reference (p's sim.pressure_reference
 * and gas.p_atm [Pa]). */
typedef struct cli_units {
  int set; /* pneu_unit_set */
  int gauge;
  double p_atm;
} cli_units;
/** --units si|engineering into *units (pneu_unit_set): CLI_NEXT if argv[*i] is another option. */
int cli_units_opt(int argc, char **argv, int *i, int *missing, int *units);
/** The unit set `set` of a command reading p. */
cli_units cli_units_of(int set, const pneu_params *p);
/** An SI value of unit si_unit ("m", "Pa", ...) in the set; its unit's name in *name. */
double cli_shown(const cli_units *cu, const char *si_unit, double si, const char **name);
/** The set a command's outputs are in: --units if given (given >= 0; -1 is "not given"), else the
 * file's sim.units. */
int cli_units_set(int given, const pneu_params *p);
/** A JSON key of an SI quantity named by its unit ("target_m", "p1_max_Pa", "v_max_m_s") in the
 * set: its name there into key ("target_mm", "p1_max_barg"; as it is if shown in SI) and the
 * value in that unit returned. */
double cli_shown_key(const cli_units *cu, const char *si_key, double si, char *key, size_t size);
/** A JSON member `"units": {"set": ..., "length": "mm", "pressure": "bar gauge", ...}` stating
 * what each kind of key is in (as the report JSON's block), then tail. */
void cli_units_json(FILE *f, const cli_units *cu, const char *tail);
/* The studies' JSON (cli/study_json.c): tune --json, fit --json. */
/** A number in JSON (null if not finite), %.10g in SI, %.15g converted. */
void cli_json_num(FILE *f, const cli_units *cu, double v);
/** `"KEY": value` of an SI quantity named by its unit (cli_shown_key), then tail. */
void cli_json_key(FILE *f, const cli_units *cu, const char *si_key, double si, const char *tail);
/** A JSON string. */
void cli_json_str(FILE *f, const char *s);
/** `"free": [{"key", "unit", "lo", "hi", "given", "value", ("sigma",) ("sensitivity",)
 * "on_bound"}, ...],` each value in the set's unit of its parameter (sigma a width, scaled only;
 * sensitivity a pure number); sigma, sensitivity may be NULL. */
void cli_json_free(FILE *f, const cli_units *cu, const struct pneu_fit_free *fr, int n,
                   const double *x0, const double *x, const double *sigma,
                   const double *sensitivity);
/** The set in words, for a summary's first line: "engineering (mm, bar gauge, degC, l/min ANR)". */
const char *cli_units_text(const cli_units *cu);

/* The CSV rows of the studies (cli/csv.c): robust's samples, sweep's points, in a unit set: the
 * header names each column's unit, and engineering values are printed with 15 digits, so that
 * a reader converting them back to SI gets the SI file's value. */
/** A number, %.10g; empty when not finite (a command never issued, a failed point). */
void cli_csv_num(FILE *f, double v);
/** n numbers, each followed by a comma. */
void cli_csv_nums(FILE *f, const double *v, int n);
/** A text field, quoted (messages hold commas and quotes). */
void cli_csv_text(FILE *f, const char *s);
/** The header of a range's parameter's column, "KEY[unit],", the unit in the set
 * ("gas.p_supply[bar gauge]"). */
void cli_csv_param_head(FILE *f, const struct pneu_fit_free *r, const cli_units *cu);
/** A value of the range's parameter in the set, followed by a comma. */
void cli_csv_param(FILE *f, const struct pneu_fit_free *r, double si, const cli_units *cu);
/** With gauge pressures, the column of their reference "p_atm[bar]," (else nothing); and its
 * value on a row. */
void cli_csv_patm_head(FILE *f, const cli_units *cu);
void cli_csv_patm(FILE *f, const cli_units *cu);
/** The header of a cycle's columns: t_B_s,t_D_s,t_stop_s,x_stop_m,error_m,steps, (x_stop_mm,
 * error_mm in engineering). */
void cli_csv_cycle_head(FILE *f, const cli_units *cu);
/** A cycle's columns, each followed by a comma. */
void cli_csv_cycle(FILE *f, const pneu_result *r, const cli_units *cu);
/** A pneu_file_writer's answer for its stream: PNEU_EIO "cannot write PATH: why" if writing f
 * failed, else PNEU_OK. */
pneu_status cli_stream_status(FILE *f, const char *path, pneu_error *err);
/** Write path atomically (pneu_file_write_atomic) inside the open output transaction; the note
 * "  wrote PATH (ROWS rows)" unless quiet. Prints the error; returns a CLI code. */
int cli_write_rows(const char *path, pneu_file_writer writer, void *ctx, size_t rows, int quiet);

/** v printed with the printf format fmt (one double), or the word none if v is not finite (a
 * cycle that never rests, an uncertainty not identified): summaries never show "nan". The text
 * lives until 16 more calls (use it in one printf). */
const char *cli_num(const char *fmt, double v, const char *none);

/** A pneu_fit_progress_fn printing cli_progress_state's lines. */
void cli_progress(void *user, int eval, double value, double best, const double *x, int n);

/** Check a --plot file name (extension) and a --plot-size "WxH" (may be NULL); prints the usage
 * error and returns nonzero if bad; fills opt if not NULL. */
int cli_plot_check(const char *path, const char *size, pneu_plot_options *opt);
/** --plot FILE and --plot-size WxH of c: the size needs a plot, the plot a known format and
 * a valid size. Returns a CLI code (usage errors). */
int cli_check_plot(const cli_args *c);
/* The outputs of a command (cli/outputs.c). */
/**
 * The nout output paths of a command (NULL entries skipped) against each other and against its
 * nin input paths, by identity (pneu_file_same: device and inode, symbolic links and ..
 * resolved), checked before any work: one file for two outputs is a usage error; an output that
 * is an input, or a path that cannot be written, fails. Prints the error; returns a CLI code.
 */
/* The file name of path without its directories (a figure's title names the file, not where
 * it was run from: "pneudrive robust paper.json", not "../examples/paper.json"). */
const char *cli_file_name(const char *path);

int cli_check_outputs(const char *cmd, const char *const *ins, int nin, const char *const *outs,
                      int nout);

/** 1 if path can be written (pneu_output_check); else prints why and returns 0. */
int cli_output_writable(const char *path);

/** 1 if the two paths name one file (pneu_file_same). */
int cli_same_file(const char *a, const char *b);

/** Begin the transaction of a command's outputs (pneu_output_begin). */
void cli_out_begin(void);
/** A line for stdout ("  wrote out.csv (615 rows)"), printed only once the outputs are
 * committed. */
void cli_out_note(const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 1, 2)))
#endif
    ;
/** End the transaction: rc CLI_OK commits every output and prints the notes (a failed rename
 * is printed and gives CLI_FAIL); any other rc removes them all. Returns the final CLI code. */
int cli_out_end(int rc);

/** SIGINT, SIGTERM, SIGHUP (unless ignored): remove the temporary files, say so, re-raise. */
void cli_signals_install(void);
/** Whether stderr ends in an unterminated line (a progress line drawn): the signal's message
 * then starts on a new line (cli/progress.c keeps it). */
void cli_stderr_line_open(int open);

/** Write p to path atomically, inside its own output transaction, and say so: the file config
 * edited where p differs from it (pneu_params_edit_file: each changed value in its unit, the
 * rest byte for byte), or a complete SI file if config is NULL or cannot be edited (a changed
 * netlist); returns a CLI code. quiet: no "wrote" line (stdout holds --json). */
int cli_write_params_file(const char *config, const char *path, const pneu_params *p, int quiet);

/** Load defaults, then CONFIG, then each --set, then validate. Prints the error; returns 0/1. */
int cli_load(pneu_params *p, const char *config, const char *const *sets, int nsets);
/** cli_load of c's CONFIG and --set texts; an error in a slot's text names the option given
 * (c->slot_flag: "--rtol: 1e-15 is out of range ...", not "--set sim.rtol"). */
int cli_load_args(pneu_params *p, const cli_args *c);

/* pneudrive optimal --valve-delays (cli/optimal_delays.c). */
/** Parse a list of delays in ms, "A:B:STEP" or "A,B,C" (0 to 100 ms, at most PNEU_DELAY_MAX),
 * into out [s]; CLI_OK or CLI_USAGE with the message printed. */
int cli_parse_delays(const char *v, double *out, int *n);
/** The delay study of the drive p (pneu_optimal_delays): a table (unless quiet), JSON on
 * stdout (json) or into a->output, the plot into a->plot. */
int cli_optimal_delays(const pneu_params *p, const pneu_optimal_options *o, const double *delay,
                       int n, const cli_args *a, int json, const cli_units *cu);

#endif
