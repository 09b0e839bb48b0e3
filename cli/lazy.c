/*
 * The commands above the core, loaded when used (cli.h, docs/performance.md "Fast start").
 *
 * The pneudrive program links the core library only (libpneudrive_core: SUNDIALS, Jansson,
 * udunits2): run, check, params and convert need nothing else. The other commands (plot, fit,
 * tune, optimal, sweep, robust, bench, graph, fmu, plant) and the outputs of run that need a
 * layer above the core (--plot: PLplot; -o FILE.mat: matio) live in the module
 * pneudrive-commands.so (cli/commands.c), which links the upper library (libpneudrive: PLplot,
 * Graphviz, matio, NLopt, libmodbus), MPI and libzip; it is opened here the first time one of
 * them is needed. A plain `run -o x.csv` so never maps the ~60 shared libraries those pull in.
 *
 * The module's own definitions of the functions below are hidden inside it; the ones here are
 * what the program's code (and, through the program's exported symbols, the module's callers
 * of cli_error, cli_opt, ...) sees.
 */
#define _POSIX_C_SOURCE 200809L /* readlink */
#include <dlfcn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cli.h"

#ifndef PNEU_MODULE_FROM_BIN
#define PNEU_MODULE_FROM_BIN "../lib/pneudrive"
#endif
#ifndef PNEU_MODULE_INSTALL_DIR
#define PNEU_MODULE_INSTALL_DIR "/usr/local/lib/pneudrive"
#endif
#define COMMANDS_MODULE "pneudrive-commands.so"

static const cli_commands_api *api; /* NULL until loaded */
static int load_failed;

int cli_find_module(const char *file, char *path, size_t size) {
  char exe[4096];
  const ssize_t n = readlink("/proc/self/exe", exe, sizeof exe - 1);
  if (n > 0) {
    exe[n] = '\0';
    char *slash = strrchr(exe, '/');
    if (slash) *slash = '\0';
    int k = snprintf(path, size, "%s/%s", exe, file); /* the build tree */
    if (k > 0 && (size_t)k < size && access(path, R_OK) == 0) return 0;
    k = snprintf(path, size, "%s/%s/%s", exe, PNEU_MODULE_FROM_BIN, file); /* installed */
    if (k > 0 && (size_t)k < size && access(path, R_OK) == 0) return 0;
  }
  snprintf(path, size, "%s/%s", PNEU_MODULE_INSTALL_DIR, file);
  return access(path, R_OK) == 0 ? 0 : -1;
}

/* The module's table, loaded once; NULL (the error printed once) if it cannot be loaded. */
static const cli_commands_api *commands(void) {
  if (api || load_failed) return api;
  char path[4200];
  if (cli_find_module(COMMANDS_MODULE, path, sizeof path) != 0) {
    load_failed = 1;
    cli_error("cannot find %s beside this program or in %s (a broken installation)",
              COMMANDS_MODULE, PNEU_MODULE_INSTALL_DIR);
    return NULL;
  }
  void *h = dlopen(path, RTLD_NOW | RTLD_LOCAL);
  const cli_commands_api *a = h ? (const cli_commands_api *)dlsym(h, "cli_commands") : NULL;
  if (!a || a->version != CLI_COMMANDS_VERSION) {
    load_failed = 1;
    const char *why = h ? (a ? "another build's module" : "no cli_commands table") : dlerror();
    cli_error("cannot load %s: %s", path, why ? why : "unknown error");
    return NULL;
  }
  api = a;
  return api;
}

int cli_command(const char *name, int argc, char **argv) {
  const cli_commands_api *a = commands();
  if (!a) return CLI_FAIL;
  for (int i = 0; i < a->ncommands; ++i)
    if (strcmp(a->command[i].name, name) == 0) return a->command[i].fn(argc, argv);
  cli_error("internal: the command \"%s\" is missing from %s", name, COMMANDS_MODULE);
  return CLI_FAIL;
}

int cli_plot_check(const char *path, const char *size, pneu_plot_options *opt) {
  const cli_commands_api *a = commands();
  return a ? a->plot_check(path, size, opt) : CLI_FAIL;
}

int cli_plot_write(const pneu_trace *tr, const pneu_report *rep, const char *path,
                   const char *size, const char *title, int quiet, const cli_units *cu) {
  const cli_commands_api *a = commands();
  return a ? a->plot_write(tr, rep, path, size, title, quiet, cu) : CLI_FAIL;
}

pneu_status cli_trace_write_mat(const pneu_trace *tr, const pneu_params *p, const char *path,
                                int units, pneu_error *err) {
  const cli_commands_api *a = commands();
  if (!a) return pneu_error_set(err, PNEU_EIO, "write %s: the MAT writer cannot be loaded", path);
  return a->write_mat(tr, p, path, units, p->sim.pressure_reference == 1, p->gas.p_atm, err);
}

int cli_free_option(const char *cmd, const char *option, const char *value, pneu_fit_free *fr,
                    int *nfree) {
  const cli_commands_api *a = commands();
  return a ? a->free_option(cmd, option, value, fr, nfree) : CLI_FAIL;
}

/* MPI starts only when the environment says mpirun launched the process (cli/mpi.c). */
void cli_mpi_init(int *argc, char ***argv) {
  if (!getenv("OMPI_COMM_WORLD_SIZE") && !getenv("PMI_SIZE") && !getenv("PMIX_RANK")) return;
  const cli_commands_api *a = commands();
  if (a) a->mpi_init(argc, argv);
}

void cli_mpi_finalize(void) {
  if (api) api->mpi_finalize();
}

int cli_mpi_rank(void) { return api ? api->mpi_rank() : 0; }
int cli_mpi_size(void) { return api ? api->mpi_size() : 1; }

int cli_load_types(void) {
  const char *list = getenv("PNEUDRIVE_TYPES");
  while (list && *list) {
    const char *end = strchr(list, ':');
    const size_t len = end ? (size_t)(end - list) : strlen(list);
    char path[4096];
    if (len > 0 && len < sizeof path) {
      memcpy(path, list, len);
      path[len] = '\0';
      /* global: the module's types register into the core this program links (types.h) */
      if (!dlopen(path, RTLD_NOW | RTLD_GLOBAL)) {
        cli_error("PNEUDRIVE_TYPES: cannot load %s: %s", path, dlerror());
        return CLI_FAIL;
      }
    }
    list = end ? end + 1 : NULL;
  }
  return CLI_OK;
}
