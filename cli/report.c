/* The five-stage report as a table on stdout (run --report, plot --report). */
#include <math.h>
#include <stdio.h>

#include "cli.h"

/* "%*.*f" or a dash for NaN; values that round to zero print as 0, not -0. */
static void cell(double v, int width, int prec) {
  if (isfinite(v))
    printf(" %*.*f", width, prec, fabs(v) < 0.5 * pow(10.0, -prec) ? 0.0 : v);
  else
    printf(" %*s", width, "-");
}

void cli_print_report(const pneu_report *rep, const pneu_result *res, const cli_units *cu) {
  /* pressures in bar: absolute, or gauge in an engineering set with a gauge reference */
  const int gauge = cu && cu->gauge;
  const double zero = gauge ? cu->p_atm : 0.0;
  printf("five-stage report (settled: |a| <= %g m/s^2 for %g s)\n", rep->options.a_settle,
         rep->options.t_settle);
  printf("  %-13s %8s %8s %8s %8s %8s %8s %8s %8s\n", "stage", "start", "end", "v_mean", "v_max",
         "v_min", "p1_end", "p2_end", "x_end");
  printf("  %-13s %8s %8s %8s %8s %8s %8s %8s %8s\n", "", "[s]", "[s]", "[m/s]", "[m/s]", "[m/s]",
         gauge ? "[barg]" : "[bar]", gauge ? "[barg]" : "[bar]", "[mm]");
  for (int s = 0; s < PNEU_STAGE_COUNT; ++s) {
    const pneu_stage_report *st = &rep->stage[s];
    printf("  %-13s", pneu_stage_name(s));
    if (!st->present) {
      printf(" %8s  (not reached)\n", "-");
      continue;
    }
    cell(st->t_start, 8, 4);
    cell(st->t_end, 8, 4);
    cell(st->v_mean, 8, 4);
    cell(st->v_max, 8, 4);
    cell(st->v_min, 8, 4);
    cell((st->p1_end - zero) * 1e-5, 8, 3);
    cell((st->p2_end - zero) * 1e-5, 8, 3);
    cell(st->x_end * 1e3, 8, 2);
    printf("\n");
  }
  if (gauge)
    printf("  pressures bar gauge (relative to p_atm = %.5g bar);", 1e-5 * cu->p_atm);
  else
    printf("  pressures absolute;");
  if (rep->stopped)
    printf(" at rest braked at t = %.4f s, x = %.2f mm", rep->t_stop, rep->x_stop * 1e3);
  else
    printf(" not at rest by t = %.4f s, x = %.2f mm", rep->t_last, rep->x_stop * 1e3);
  if (res && isfinite(res->x_target))
    printf(" (target %.2f mm, error %+.2f mm)", res->x_target * 1e3, res->error * 1e3);
  printf("\n");
}

