/* pneudrive tune: switching points for the shortest cycle at the required accuracy. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "cli.h"
#include "pneudrive/fit.h"
#include "pneudrive/output.h"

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

/* tune's own options (a cli_own_fn); c->user is the pneu_tune_options. */
static int tune_opt(cli_args *c, int argc, char **argv, int *i, int *missing) {
  pneu_tune_options *opt = c->user;
  const int rc = cli_accuracy_opt(argc, argv, i, missing, &opt->accuracy);
  if (rc != CLI_NEXT) return rc;
  return cli_search_opt(argc, argv, i, missing, &opt->starts, &opt->max_evals);
}

int cli_tune(int argc, char **argv) {
  pneu_fit_free fr[PNEU_FIT_MAX_FREE];
  pneu_tune_options opt = pneu_tune_default_options();
  cli_args a = {.cmd = "tune",
                .help = tune_help,
                .accept = CLI_ARG_QUIET | CLI_ARG_OUTPUT | CLI_ARG_SET | CLI_ARG_FREE,
                .own = tune_opt,
                .user = &opt,
                .fr = fr};
  int rc = cli_parse_args(&a, argc, argv);
  if (rc || a.help_shown) return rc;
  if (!a.config || a.nfree == 0) {
    cli_error("tune: need CONFIG and at least one --free (try pneudrive tune --help)");
    return CLI_USAGE;
  }
  if ((rc = cli_check_outputs("tune", &a.config, 1, &a.output, 1))) return rc; /* before the search */
  pneu_params p;
  rc = cli_load(&p, a.config, a.sets, a.nsets);
  if (rc) return rc;
  pneu_error err;
  pneu_tune_result *res = malloc(sizeof *res);
  if (!res) {
    cli_error("out of memory");
    return CLI_FAIL;
  }
  cli_progress_state ps = {.quiet = a.quiet, .best = INFINITY, .fr = fr, .what = "t_stop [s]"};
  if (!a.quiet)
    printf("pneudrive tune %s: %d parameters, accuracy %.3g mm, %d starts x %d evaluations\n",
           a.config, a.nfree, 1e3 * opt.accuracy, opt.starts, opt.max_evals);
  if (pneu_tune(&p, fr, a.nfree, &opt, cli_progress, &ps, res, &err)) {
    cli_error("%s", err.message);
    free(res);
    return CLI_FAIL;
  }
  printf("cycle %.4f s, error %+.3f mm  ->  %.4f s, error %+.3f mm  (%d evaluations)%s\n",
         res->t_stop0, 1e3 * res->error0, res->t_stop, 1e3 * res->error, res->evals,
         res->feasible ? "" : "  NO FEASIBLE POINT FOUND: parameters left as given");
  for (int j = 0; j < a.nfree; ++j)
    printf("  %-28s %12.6g -> %12.6g %s\n", fr[j].key, res->x0[j], res->x[j],
           pneu_param_find(fr[j].key)->unit);
  rc = res->feasible ? CLI_OK : CLI_FAIL;
  if (a.output && res->feasible) rc = cli_write_params_file(a.output, &res->tuned);
  free(res);
  return rc;
}
