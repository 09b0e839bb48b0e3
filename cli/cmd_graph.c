/* pneudrive graph: draw the netlist a parameter file builds (pneudrive/graph.h). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "pneudrive/graph.h"
#include "pneudrive/netlist.h"
#include "pneudrive/output.h"

static const char graph_help[] =
    "usage: pneudrive graph CONFIG -o FILE.svg|FILE.png|FILE.dot [--set KEY=VALUE]...\n"
    "                       [--title TEXT] [--dpi N] [--no-legend] [-q]\n"
    "\n"
    "Draw the circuit that CONFIG builds as a pneumatic diagram (Graphviz, dot layout): one\n"
    "node per component (reservoirs, chambers, restrictions, distributors, bodies, brake,\n"
    "sensors, PLC) with its name, label and key values in datasheet units (mm, cm², cm³,\n"
    "bar absolute, g, N/mm, l/(s·bar)); gas links solid, mechanical links double, signal links\n"
    "dashed; a legend. .dot writes the DOT text (no layout), .svg and .png are laid out and\n"
    "rendered. The file is written atomically (temporary file + rename).\n"
    "\n"
    "options:\n"
    "  -o, --output FILE  the drawing: FILE.svg, FILE.png or FILE.dot (FILE.gv)\n"
    "  --set KEY=VALUE    override a parameter of CONFIG first (repeatable)\n"
    "  --title TEXT       heading (default: CONFIG and its model level)\n"
    "  --dpi N            PNG resolution, 36 to 600 dots per inch (default 96)\n"
    "  --no-legend        leave the legend out\n"
    "  -q, --quiet        no \"wrote ...\" line\n"
    "  -h, --help         this help\n"
    "\n"
    "exit status: 0 success, 1 input or output error, 2 usage error\n"
    "\n"
    "example:\n"
    "  pneudrive graph examples/paper_circuit.json -o out/circuit.svg\n";

typedef struct graph_opts {
  const char *title, *dpi;
  int no_legend;
} graph_opts;

/* graph's own options (a cli_own_fn): --title, --dpi, --no-legend into c->user. */
static int graph_opt(cli_args *c, int argc, char **argv, int *i, int *missing) {
  graph_opts *o = c->user;
  if (cli_str_opt(argc, argv, i, "--title", &o->title, missing) ||
      cli_str_opt(argc, argv, i, "--dpi", &o->dpi, missing))
    return CLI_OK;
  if (cli_flag_opt(argv, *i, "--no-legend", &o->no_legend)) return CLI_OK;
  return CLI_NEXT;
}

int cli_graph(int argc, char **argv) {
  graph_opts go = {NULL, NULL, 0};
  cli_args a = {.cmd = "graph",
                .help = graph_help,
                .accept = CLI_ARG_QUIET | CLI_ARG_OUTPUT | CLI_ARG_SET,
                .own = graph_opt,
                .user = &go};
  int rc = cli_parse_args(&a, argc, argv);
  if (rc || a.help_shown) return rc;
  if (!a.config || !a.output) {
    cli_error("graph: need CONFIG and -o FILE.svg|.png|.dot (try pneudrive graph --help)");
    return CLI_USAGE;
  }
  pneu_graph_options opt;
  pneu_graph_default_options(&opt);
  opt.legend = !go.no_legend;
  if (go.dpi && (rc = cli_count_option("--dpi", go.dpi, 36, 600, &opt.dpi))) return rc;
  if (pneu_graph_format_of(a.output) == PNEU_GRAPH_NONE) {
    cli_error("graph: %s: unknown drawing format; the name must end in .svg, .png or .dot",
              a.output);
    return CLI_FAIL;
  }
  if ((rc = cli_check_outputs("graph", &a.config, 1, &a.output, 1))) return rc;
  pneu_params p;
  if ((rc = cli_load(&p, a.config, a.sets, a.nsets))) return rc;
  pneu_error err;
  pneu_netlist *nl = NULL;
  if (pneu_netlist_create(&nl, &p, &err)) {
    cli_error("%s: %s", a.config, err.message);
    return CLI_FAIL;
  }
  char title[512];
  snprintf(title, sizeof title, "%s (%s level)", a.config,
           p.control.level == PNEU_LEVEL_CIRCUIT ? "circuit" : "program");
  opt.title = go.title ? go.title : title;
  cli_out_begin();
  if (pneu_graph_write(nl, a.output, &opt, &err)) {
    cli_error("%s", err.message);
    rc = CLI_FAIL;
  } else if (!a.quiet) {
    cli_out_note("  wrote %s (%d components, %d links)", a.output, pneu_netlist_count(nl),
                 pneu_netlist_link_count(nl));
  }
  pneu_netlist_destroy(nl);
  return cli_out_end(rc);
}
