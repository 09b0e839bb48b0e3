/*
 * The cycle time as a function of the on/off valves' switching delay (issue 25 item 2, the fair
 * comparison): at each delay control.valve.delay the schemes of pneu_optimal are searched again
 * with the same actuator model on every valve (src/circuit/valvetiming.c), so each scheme gets
 * its best command for the slower valves, not the instant valves' command delayed:
 *   ABCDE, solenoid Р2   the trapezoid retuned (pneu_optimal's whole-box search) with Р2's
 *                        supply and drain ports delayed like every on/off valve
 *   ABCDE, stepper Р2    the same with Р2's ports moved by the proportional Р2's stepper
 *                        (control.valve.r2 = stepper; the article's ШД on Р2 in both schemes):
 *                        only the brake valve Р3 and the jet sensor's feeds are delayed
 *   AFE                  the one-switch bang-bang command of the stepper-driven proportional Р2,
 *                        F searched again; its brake valve Р3 delayed
 *   N switches           the multi-switch command (opt->switches >= 2), searched again
 * control.valve.tau is the configuration's at every point. A scheme with no positioned command
 * at a delay is reported infeasible there (its time NaN), not an error.
 */
#include <math.h>
#include <stdlib.h>

#include "pneudrive/fit.h"

const char *pneu_delay_scheme_name(int i) {
  static const char *const names[PNEU_DELAY_SCHEMES] = {"abcde_solenoid", "abcde_stepper", "afe",
                                                        "multi"};
  return i >= 0 && i < PNEU_DELAY_SCHEMES ? names[i] : NULL;
}

static void take(pneu_delay_point *pt, int i, const pneu_optimal_cycle *cy) {
  pt->feasible[i] = cy->feasible;
  pt->t[i] = cy->feasible ? cy->t_stop : NAN;
}

pneu_status pneu_optimal_delays(const pneu_params *p, const pneu_optimal_options *opt,
                                const double *delay, int n, pneu_delay_point *out,
                                pneu_error *err) {
  const pneu_optimal_options o = opt ? *opt : pneu_optimal_default_options();
  if (n < 1 || n > PNEU_DELAY_MAX)
    return pneu_error_set(err, PNEU_EINVAL, "optimal: %d valve delays: expected 1 to %d", n,
                          PNEU_DELAY_MAX);
  for (int k = 0; k < n; ++k)
    if (!(delay[k] >= 0 && delay[k] <= 0.1))
      return pneu_error_set(err, PNEU_ERANGE,
                            "optimal: valve delay %g s is outside [0, 0.1] s "
                            "(control.valve.delay)", delay[k]);
  pneu_optimal_result *r = malloc(sizeof *r);
  if (!r) return pneu_error_set(err, PNEU_ENOMEM, "optimal: out of memory");
  pneu_status st = PNEU_OK;
  for (int k = 0; k < n && !st; ++k) {
    pneu_delay_point *pt = &out[k];
    pt->delay = delay[k];
    for (int i = 0; i < PNEU_DELAY_SCHEMES; ++i) pt->t[i] = NAN, pt->feasible[i] = 0;
    pneu_params q = *p;
    q.control.valve.delay = delay[k];
    q.control.valve.r2 = PNEU_R2_SOLENOID;
    pneu_optimal_options a = o;
    a.pmp = 0;
    a.method = PNEU_OPTIMAL_BANG; /* the bang-bang commands of pneu_optimal, not its direct one */
    a.tune_abcde = 1;
    pneu_error e;
    /* a point where a scheme has no positioned command is infeasible there, not an error;
     * a bad input (the same at every delay) shows at the first */
    pneu_status s = pneu_optimal(&q, &a, r, &e);
    if (s && k == 0) st = pneu_error_set(err, s, "%s", e.message);
    if (!s) {
      take(pt, PNEU_DELAY_ABCDE, &r->abcde);
      take(pt, PNEU_DELAY_AFE, &r->afe);
      if (o.switches > 1) take(pt, PNEU_DELAY_MULTI, &r->multi);
    }
    q.control.valve.r2 = PNEU_R2_STEPPER;
    a.switches = 1;
    if (!st && !(s = pneu_optimal(&q, &a, r, &e))) take(pt, PNEU_DELAY_ABCDE_STEPPER, &r->abcde);
  }
  free(r);
  return st;
}
