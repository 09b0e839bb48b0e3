/* pneudrive tune: switching points for the shortest cycle at the required accuracy. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "pneudrive/fit.h"
#include "pneudrive/output.h"

#define MAX_SETS 256

static const char tune_help[] =
    "usage: pneudrive tune CONFIG --free KEY:LO:HI [--free ...] [--accuracy DL] [-o TUNED.json]\n"
    "                      [--starts N] [--max-evals N] [--set KEY=VALUE]... [-q]\n"
    "\n"
    "Find the shortest cycle that still stops within the required accuracy of the target:\n"
    "minimise the time at rest braked over the free parameters (switching points, throttles)\n"
    "subject to |x_stop - control.x_target| <= DL (NLopt COBYLA, several starts).\n"
    "\n"
    "options:\n"
    "  --free KEY:LO:HI   a tuned parameter and its bounds; units allowed (control.x_slow:250mm:350mm)\n"
    "  --accuracy DL      required positioning accuracy ΔL_max, e.g. \"0.5 mm\" (default 0.5 mm)\n"
    "  -o, --output FILE  write the complete tuned parameter file\n"
    "  --starts N         COBYLA starts (default 4)\n"
    "  --max-evals N      evaluations per start (default 200)\n"
    "  --set KEY=VALUE    override a parameter of CONFIG first (repeatable)\n"
    "  -q, --quiet        no progress lines\n"
    "\n"
    "example:\n"
    "  pneudrive tune examples/paper.json --free control.x_slow:250mm:355mm \\\n"
    "      --free control.x_brake:355mm:366mm --accuracy 0.5mm -o out/tuned.json\n";

int cli_tune(int argc, char **argv) {
  const char *config = NULL, *output = NULL;
  const char *sets[MAX_SETS];
  int nsets = 0, nfree = 0, quiet = 0, rc;
  pneu_fit_free fr[PNEU_FIT_MAX_FREE];
  pneu_tune_options opt = pneu_tune_default_options();
  pneu_error err;
  for (int i = 1; i < argc; ++i) {
    const char *v = NULL, *a = argv[i];
    int missing = 0;
    if (strcmp(a, "-h") == 0 || strcmp(a, "--help") == 0) {
      fputs(tune_help, stdout);
      return CLI_OK;
    } else if (strcmp(a, "-q") == 0 || strcmp(a, "--quiet") == 0) {
      quiet = 1;
    } else if (cli_opt(argc, argv, &i, "--free", NULL, &v, &missing)) {
      if (!missing && (rc = cli_free_option("tune", v, fr, &nfree))) return rc;
    } else if (cli_opt(argc, argv, &i, "--accuracy", NULL, &v, &missing)) {
      if (!missing && (pneu_units_convert(v, "m", 0, 101325.0, &opt.accuracy, &err) ||
                       !(opt.accuracy > 0))) {
        cli_error("--accuracy: \"%s\" is not a positive length (e.g. \"0.5 mm\")", v);
        return CLI_USAGE;
      }
    } else if (cli_opt(argc, argv, &i, "--output", "-o", &v, &missing)) {
      output = v;
    } else if (cli_opt(argc, argv, &i, "--set", NULL, &v, &missing)) {
      if (!missing && nsets < MAX_SETS) sets[nsets++] = v;
    } else if (cli_opt(argc, argv, &i, "--starts", NULL, &v, &missing)) {
      if (!missing && (rc = cli_count_option("--starts", v, 1, 1000, &opt.starts))) return rc;
    } else if (cli_opt(argc, argv, &i, "--max-evals", NULL, &v, &missing)) {
      if (!missing && (rc = cli_count_option("--max-evals", v, 10, 1000000, &opt.max_evals)))
        return rc;
    } else if (a[0] == '-' && a[1]) {
      cli_error("tune: unknown option \"%s\" (try pneudrive tune --help)", a);
      return CLI_USAGE;
    } else if (!config) {
      config = a;
    } else {
      cli_error("tune: unexpected argument \"%s\"", a);
      return CLI_USAGE;
    }
    if (missing) {
      cli_error("tune: option %s needs a value", a);
      return CLI_USAGE;
    }
  }
  if (!config || nfree == 0) {
    cli_error("tune: need CONFIG and at least one --free (try pneudrive tune --help)");
    return CLI_USAGE;
  }
  pneu_params p;
  rc = cli_load(&p, config, sets, nsets);
  if (rc) return rc;
  pneu_tune_result *res = malloc(sizeof *res);
  if (!res) {
    cli_error("out of memory");
    return CLI_FAIL;
  }
  cli_progress_state ps = {.quiet = quiet, .best = INFINITY, .fr = fr, .what = "t_stop [s]"};
  if (!quiet)
    printf("pneudrive tune %s: %d parameters, accuracy %.3g mm, %d starts x %d evaluations\n",
           config, nfree, 1e3 * opt.accuracy, opt.starts, opt.max_evals);
  if (pneu_tune(&p, fr, nfree, &opt, cli_progress, &ps, res, &err)) {
    cli_error("%s", err.message);
    free(res);
    return CLI_FAIL;
  }
  printf("cycle %.4f s, error %+.3f mm  ->  %.4f s, error %+.3f mm  (%d evaluations)%s\n",
         res->t_stop0, 1e3 * res->error0, res->t_stop, 1e3 * res->error, res->evals,
         res->feasible ? "" : "  NO FEASIBLE POINT FOUND: parameters left as given");
  for (int j = 0; j < nfree; ++j)
    printf("  %-28s %12.6g -> %12.6g %s\n", fr[j].key, res->x0[j], res->x[j],
           pneu_param_find(fr[j].key)->unit);
  rc = res->feasible ? CLI_OK : CLI_FAIL;
  if (output && res->feasible) rc = cli_write_params_file(output, &res->tuned);
  free(res);
  return rc;
}
