/*
 * The module pneudrive-commands.so (cli/lazy.c): the commands and outputs that need a layer
 * above the core library (PLplot, Graphviz, matio, NLopt, libmodbus, MPI, libzip). It is
 * compiled with hidden visibility, so its definitions bind inside it; only this table is
 * exported, and the program finds it by name.
 */
#include "cli.h"

static const cli_command_entry entries[] = {
    {"plot", cli_plot},       {"bench", cli_bench}, {"fit", cli_fit},
    {"tune", cli_tune},       {"optimal", cli_optimal}, {"sweep", cli_sweep},
    {"graph", cli_graph},     {"robust", cli_robust}, {"fmu", cli_fmu},
    {"plant", cli_plant},     {"report", cli_report},
};

__attribute__((visibility("default"))) extern const cli_commands_api cli_commands;
const cli_commands_api cli_commands = {
    CLI_COMMANDS_VERSION,
    (int)(sizeof entries / sizeof entries[0]),
    entries,
    cli_plot_check,
    cli_plot_write,
    pneu_trace_write_mat_units,
    cli_free_option,
    cli_mpi_init,
    cli_mpi_finalize,
    cli_mpi_rank,
    cli_mpi_size,
};
