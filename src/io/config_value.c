/*
 * Values of the parameter file (src/io/config.h): a real is a JSON number (SI) or a string
 * "<number> <unit>" (pneu_units_convert), an enum one of its names, a table [[x, y], ...] of 1 to
 * PNEU_TABLE_MAX points with x [m] strictly increasing and y in the entry's unit. Each is checked
 * against the table's range before it is stored.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "io/config.h"
#include "io/jsonpos.h"
#include "io/units.h"

#define AT_CAP 600 /* "KEY[i][j]" of a table point: keys are from the parameter table */

/* 1 if a typed absolute pressure (gauge_ok) without its own mark is read as gauge. */
static int as_gauge(const pneu_loader *ld, int gauge_ok) {
  return gauge_ok && ld->p->sim.pressure_reference == 1;
}

/* "[min, max] unit": the SI range, then " ([a, b] unit)" in the unit the value was typed in (a
 * unit string's own, "psig", "bar gauge") or else the key's display unit ("mm", "bar"; "bar
 * gauge" if bare numbers are gauge, sim.pressure_reference); the SI unit is not repeated. */
static void range_in_units(const pneu_loader *ld, const pneu_param_info *in, const json_t *v,
                           int gauge_ok, char *buf, size_t size) {
  const int dimless = strcmp(in->unit, "1") == 0;
  const char lo = in->range_flags & PNEU_RANGE_MIN_OPEN ? '(' : '[';
  const char hi = in->range_flags & PNEU_RANGE_MAX_OPEN ? ')' : ']';
  int used = snprintf(buf, size, "%c%g, %g%c %s", lo, in->min, in->max, hi,
                      dimless ? "(dimensionless)" : in->unit);
  if (used < 0 || (size_t)used >= size) return;
  double a = 1, b = 0, p_atm = ld->p->gas.p_atm;
  char unit[200];
  const int gauge = as_gauge(ld, gauge_ok);
  double a0, b0;
  if (json_is_string(v) && pneu_units_map(json_string_value(v), in->unit, gauge_ok, gauge, p_atm,
                                          &a, &b, unit, sizeof unit)) {
    if (strcmp(unit, in->unit) == 0 && !gauge) return;
    if (gauge && pneu_units_map(json_string_value(v), in->unit, gauge_ok, 0, p_atm, &a0, &b0,
                                unit, sizeof unit) &&
        b0 != b) { /* gauge by the reference, not by its own mark */
      size_t n = strlen(unit);
      snprintf(unit + n, sizeof unit - n, " gauge");
    }
  } else {
    double s;
    pneu_param_info real = *in; /* a table's y has the display unit of its unit */
    real.kind = PNEU_PARAM_REAL;
    const char *u = pneu_param_display_unit(&real, &s);
    if (!u) {
      if (!gauge) return;
      u = in->unit, s = 1;
    }
    a = s;
    b = gauge ? p_atm : 0;
    snprintf(unit, sizeof unit, "%s%s", u, gauge ? " gauge" : "");
  }
  snprintf(buf + used, size - (size_t)used, " (%c%.6g, %.6g%c %s)", lo, (in->min - b) / a,
           (in->max - b) / a, hi, unit);
}

/* A real from a JSON number (SI) or "<number> <unit>" string; `shown` echoes it for messages. A
 * gauge_ok number is gauge (p_atm added) under sim.pressure_reference = gauge. */
static pneu_status get_real(const pneu_loader *ld, const json_t *v, const char *unit, int gauge,
                            const char *at, const char *key, const char *what, double *out,
                            char *shown, size_t shown_size) {
  char num[40];
  if (json_is_number(v)) {
    *out = json_number_value(v);
    if (!isfinite(*out))
      return pneu_cfg_fail(ld, PNEU_ERANGE, at, key, "%s%s is not a finite number", what, "value");
    pneu_json_fmt_num(*out, shown, shown_size);
    if (as_gauge(ld, gauge)) {
      *out += ld->p->gas.p_atm;
      pneu_json_fmt_num(*out, num, sizeof num);
      size_t n = strlen(shown);
      snprintf(shown + n, shown_size - n, " Pa gauge (%s Pa absolute)", num);
    }
    return PNEU_OK;
  }
  if (json_is_string(v)) {
    pneu_error ue;
    pneu_error_clear(&ue);
    const char *s = json_string_value(v);
    pneu_status st =
        pneu_units_convert_as(s, unit, gauge, as_gauge(ld, gauge), ld->p->gas.p_atm, out, &ue);
    if (st != PNEU_OK) return pneu_cfg_fail(ld, st, at, key, "%s%s", what, ue.message);
    double own = *out; /* as its own marks say: differs if the reference made it gauge */
    if (as_gauge(ld, gauge) &&
        pneu_units_convert_as(s, unit, gauge, 0, ld->p->gas.p_atm, &own, &ue) != PNEU_OK)
      own = *out;
    pneu_json_fmt_num(*out, num, sizeof num);
    snprintf(shown, shown_size, "%s (\"%.60s\"%s)", num, s,
             own != *out ? ", gauge by sim.pressure_reference" : "");
    return PNEU_OK;
  }
  return pneu_cfg_fail(ld, PNEU_ETYPE, at, key,
              "%sexpected a number or a \"<number> <unit>\" string, got %s", what, pneu_cfg_json_kind(v));
}

pneu_status pneu_cfg_real(const pneu_loader *ld, const json_t *v, const char *unit, int gauge,
                          const char *at, const char *key, double *out) {
  char shown[200];
  return get_real(ld, v, unit, gauge, at, key, "", out, shown, sizeof shown);
}

static pneu_status apply_real(const pneu_loader *ld, const pneu_param_info *in, const json_t *v) {
  double x;
  char shown[200], range[320];
  const int gauge_ok = (in->flags & PNEU_PARAM_GAUGE_OK) != 0;
  pneu_status st = get_real(ld, v, in->unit, gauge_ok, NULL, in->key, "", &x, shown,
                            sizeof shown);
  if (st != PNEU_OK) return st;
  if (!pneu_param_in_range(in, x)) {
    char hint[160];
    range_in_units(ld, in, v, gauge_ok, range, sizeof range);
    hint[0] = '\0';
    if (json_is_number(v)) {
      const double typed = json_number_value(v);
      if (!as_gauge(ld, gauge_ok)) {
        pneu_param_unit_hint(in, typed, ld->p->gas.p_atm, hint, sizeof hint);
      } else { /* gauge numbers: the display unit is gauge too */
        double s;
        const char *u = pneu_param_display_unit(in, &s);
        if (u && pneu_param_in_range(in, typed * s + ld->p->gas.p_atm))
          snprintf(hint, sizeof hint, "; did you mean \"%g %s\" (gauge)?", typed, u);
      }
    }
    return pneu_cfg_fail(ld, PNEU_ERANGE, NULL, in->key, "%s is out of range %s%s", shown, range,
                         hint);
  }
  *(double *)pneu_param_ptr(ld->p, in) = x;
  return PNEU_OK;
}

/* "\"a\", \"b\" or \"c\"" */
static void enum_choices(const pneu_param_info *in, char *buf, size_t size) {
  size_t used = 0, count = 0;
  buf[0] = '\0';
  while (in->enum_names[count]) ++count;
  for (size_t i = 0; i < count && used < size; ++i)
    used += (size_t)snprintf(buf + used, size - used, "%s\"%s\"",
                             i == 0 ? "" : i + 1 == count ? " or " : ", ", in->enum_names[i]);
}

static pneu_status apply_enum(const pneu_loader *ld, const pneu_param_info *in, const json_t *v) {
  char choices[256];
  enum_choices(in, choices, sizeof choices);
  if (!json_is_string(v))
    return pneu_cfg_fail(ld, PNEU_ETYPE, NULL, in->key, "expected %s, got %s", choices, pneu_cfg_json_kind(v));
  const char *s = json_string_value(v);
  for (int i = 0; in->enum_names[i]; ++i) {
    if (strcmp(in->enum_names[i], s) == 0) {
      *(int *)pneu_param_ptr(ld->p, in) = i;
      return PNEU_OK;
    }
  }
  return pneu_cfg_fail(ld, PNEU_ERANGE, NULL, in->key, "unknown value \"%.60s\"; expected %s", s, choices);
}

static pneu_status apply_table(const pneu_loader *ld, const pneu_param_info *in, const json_t *v) {
  char at[AT_CAP], what[48], sx[200], sy[200], prev[200], range[320];
  if (!json_is_array(v))
    return pneu_cfg_fail(ld, PNEU_ETYPE, NULL, in->key, "expected a table [[x, y], ...], got %s",
                pneu_cfg_json_kind(v));
  size_t n = json_array_size(v);
  if (n == 0)
    return pneu_cfg_fail(ld, PNEU_ERANGE, NULL, in->key, "empty table; give 1 to %d [x, y] points",
                PNEU_TABLE_MAX);
  if (n > PNEU_TABLE_MAX) {
    snprintf(at, sizeof at, "%s[%d]", in->key, PNEU_TABLE_MAX);
    return pneu_cfg_fail(ld, PNEU_ERANGE, at, in->key, "%zu points; at most %d are allowed", n,
                PNEU_TABLE_MAX);
  }
  pneu_table t;
  memset(&t, 0, sizeof t);
  t.n = (int)n;
  for (size_t i = 0; i < n; ++i) {
    const json_t *pt = json_array_get(v, i);
    snprintf(at, sizeof at, "%s[%zu]", in->key, i);
    snprintf(what, sizeof what, "point %zu: ", i + 1);
    if (!json_is_array(pt))
      return pneu_cfg_fail(ld, PNEU_ETYPE, at, in->key, "point %zu: expected an [x, y] pair, got %s",
                  i + 1, pneu_cfg_json_kind(pt));
    if (json_array_size(pt) != 2)
      return pneu_cfg_fail(ld, PNEU_ETYPE, at, in->key,
                  "point %zu: expected an [x, y] pair, got an array of %zu value%s", i + 1,
                  json_array_size(pt), json_array_size(pt) == 1 ? "" : "s");
    char atx[AT_CAP + 8], aty[AT_CAP + 8];
    snprintf(atx, sizeof atx, "%s[0]", at);
    snprintf(aty, sizeof aty, "%s[1]", at);
    pneu_status st = get_real(ld, json_array_get(pt, 0), in->x_unit ? in->x_unit : "m", 0, atx, in->key, what, &t.x[i],
                              sx, sizeof sx);
    if (st != PNEU_OK) return st;
    st = get_real(ld, json_array_get(pt, 1), in->unit, 0, aty, in->key, what, &t.y[i], sy,
                  sizeof sy);
    if (st != PNEU_OK) return st;
    if (!pneu_param_in_range(in, t.y[i])) {
      range_in_units(ld, in, json_array_get(pt, 1), 0, range, sizeof range);
      return pneu_cfg_fail(ld, PNEU_ERANGE, aty, in->key, "point %zu: y = %s is out of range %s", i + 1,
                  sy, range);
    }
    if (i > 0 && !(t.x[i] > t.x[i - 1]))
      return pneu_cfg_fail(ld, PNEU_ECONSIST, atx, in->key,
                  "point %zu: x = %s is not greater than the previous x = %s; x must be strictly "
                  "increasing",
                  i + 1, sx, prev);
    memcpy(prev, sx, sizeof prev);
  }
  *(pneu_table *)pneu_param_ptr(ld->p, in) = t;
  return PNEU_OK;
}

pneu_status pneu_cfg_apply(const pneu_loader *ld, const pneu_param_info *in, const json_t *v) {
  switch (in->kind) {
    case PNEU_PARAM_REAL: return apply_real(ld, in, v);
    case PNEU_PARAM_ENUM: return apply_enum(ld, in, v);
    case PNEU_PARAM_TABLE: return apply_table(ld, in, v);
  }
  return pneu_cfg_fail(ld, PNEU_EINVAL, NULL, in->key, "internal: unknown parameter kind %d", (int)in->kind);
}

