/* pneudrive check: validate a parameter file without simulating. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"

static const char check_help[] =
    "usage: pneudrive check CONFIG [--set KEY=VALUE]...\n"
    "\n"
    "Validate a parameter file: syntax, keys, types, units, ranges and consistency (switch\n"
    "points in order and inside the stroke, ...). Prints \"CONFIG: ok\" or one located error.\n"
    "Values may carry units (\"40 mm\", \"6 bar\", \"20 degC\", \"1.2 l/(s.bar)\"); pressures are\n"
    "absolute unless written \"... gauge\". pneudrive params lists every key, unit and range.\n"
    "\n"
    "example:\n"
    "  pneudrive check examples/paper.json\n";

int cli_check(int argc, char **argv) {
  const char *config = NULL;
  const char *sets[256];
  int nsets = 0;
  for (int i = 1; i < argc; ++i) {
    const char *v;
    int missing;
    if (strcmp(argv[i], "-h") == 0 || strcmp(argv[i], "--help") == 0) {
      fputs(check_help, stdout);
      return CLI_OK;
    } else if (cli_opt(argc, argv, &i, "--set", NULL, &v, &missing)) {
      if (missing || nsets >= 256) {
        cli_error("check: --set needs KEY=VALUE");
        return CLI_USAGE;
      }
      sets[nsets++] = v;
    } else if (argv[i][0] == '-' || config) {
      cli_error("check: unexpected argument \"%s\" (try pneudrive check --help)", argv[i]);
      return CLI_USAGE;
    } else {
      config = argv[i];
    }
  }
  if (!config) {
    cli_error("check: missing CONFIG");
    return CLI_USAGE;
  }
  pneu_params p;
  int rc = cli_load(&p, config, sets, nsets);
  if (rc) return rc;
  printf("%s: ok (%s level)\n", config, p.control.level == PNEU_LEVEL_CIRCUIT ? "circuit" : "program");
  return CLI_OK;
}
