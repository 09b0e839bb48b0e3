/* The search space shared by fit and tune, see space.h. */
#include "fit/space.h"

#include "io/units.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

pneu_status pneu_space_check_bounds(const pneu_param_info *in, const char *key, double lo,
                                    double hi, pneu_error *err) {
  if (lo < hi && pneu_param_in_range(in, lo) && pneu_param_in_range(in, hi)) return PNEU_OK;
  char range[160], shown[96], hint[128] = "";
  double s;
  const char *u = pneu_param_display_unit(in, &s);
  pneu_param_range_text(in, range, sizeof range);
  pneu_param_range_display(in, shown, sizeof shown);
  if (u && lo < hi && pneu_param_in_range(in, lo * s) && pneu_param_in_range(in, hi * s))
    snprintf(hint, sizeof hint, "; did you mean %g%s:%g%s?", lo, u, hi, u);
  return pneu_error_set(err, PNEU_ERANGE,
                        "%s: bounds [%g, %g] %s must be increasing and inside %s%s%s%s%s", key, lo,
                        hi, strcmp(in->unit, "1") == 0 ? "(dimensionless)" : in->unit, range,
                        shown[0] ? " (" : "", shown, shown[0] ? ")" : "", hint);
}

pneu_status pneu_space_resolve(const pneu_params *base, const pneu_fit_free *fr, int n,
                               pneu_param_info *info, double *x0, double *u0,
                               pneu_error *err) {
  if (n < 1 || n > PNEU_FIT_MAX_FREE)
    return pneu_error_set(err, PNEU_EINVAL, "%d free parameters, expected 1 to %d", n,
                          PNEU_FIT_MAX_FREE);
  for (int j = 0; j < n; ++j) {
    pneu_param_info *in = &info[j];
    if (!pneu_param_lookup(base, fr[j].key, in) || in->kind != PNEU_PARAM_REAL)
      return pneu_error_set(err, PNEU_EKEY, "%s: not a real parameter", fr[j].key);
    for (int k = 0; k < j; ++k)
      if (info[k].offset == in->offset) /* netlist.NAME.KEY and its group's key too */
        return pneu_error_set(err, PNEU_EKEY, "%s: given twice%s%s%s", fr[j].key,
                              strcmp(fr[k].key, fr[j].key) ? " (as " : "",
                              strcmp(fr[k].key, fr[j].key) ? fr[k].key : "",
                              strcmp(fr[k].key, fr[j].key) ? ")" : "");
    pneu_status st = pneu_space_check_bounds(in, fr[j].key, fr[j].lo, fr[j].hi, err);
    if (st != PNEU_OK) return st;
    x0[j] = *(const double *)((const char *)base + in->offset);
    u0[j] = fmin(1.0, fmax(0.0, (x0[j] - fr[j].lo) / (fr[j].hi - fr[j].lo)));
  }
  return PNEU_OK;
}

void pneu_space_apply(const pneu_params *base, const pneu_fit_free *fr,
                      const pneu_param_info *info, int n, const double *u,
                      pneu_params *out) {
  *out = *base;
  for (int j = 0; j < n; ++j)
    *(double *)pneu_param_ptr(out, &info[j]) = fr[j].lo + u[j] * (fr[j].hi - fr[j].lo);
}

pneu_status pneu_space_value(const pneu_params *p, const pneu_param_info *in, const char *text,
                             int level, double *out, pneu_error *err) {
  const int gauge_ok = level && (in->flags & PNEU_PARAM_GAUGE_OK) != 0;
  const int as_gauge = gauge_ok && p && p->sim.pressure_reference == 1;
  return pneu_units_convert_as(text, in->unit, gauge_ok, as_gauge, p ? p->gas.p_atm : 101325.0,
                               out, err);
}
