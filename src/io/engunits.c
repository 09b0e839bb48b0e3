/*
 * The engineering unit set of trace columns (`--units engineering`, issue 27): the column's
 * SI unit suffix becomes the engineering one, by the display units of the parameter table
 * (src/circuit/display.c: m -> mm, Pa -> bar) and two for the trace: K -> degC and a mass flow
 * kg/s -> l/min ANR (ISO 8778 normal litres, PNEU_RHO_ANR = 1.185 kg/m^3). Pressures are bar
 * absolute ("p1_bar") or bar gauge ("p1_barg", relative to the run's gas.p_atm, which the file
 * then carries as the column p_atm_bar). Time, speeds, accelerations, forces, the stage and
 * the mode stay SI.
 *
 * The one table of the output units: the trace columns (CSV, MAT) go by their name's suffix,
 * every other output (the report JSON, the studies' CSVs and summaries, the plots' axes) by
 * the SI unit through pneu_unit_out_of (include/pneudrive/io.h).
 */
#include "io/engunits.h"

#include <stdio.h>
#include <string.h>

#include "pneudrive/gas.h" /* PNEU_RHO_ANR */
#include "pneudrive/io.h"

static const struct {
  const char *si, *eng;    /* column suffixes; eng NULL: kept in SI */
  const char *unit, *name; /* the SI unit (udunits, as pneu_trace_column's) and the shown one */
  double scale, offset;
  int pressure;
} suffix[] = {
    /* longest first: "_m_s" is a speed, not metres */
    {"_m_s2", NULL, "m/s^2", NULL, 1, 0, 0},
    {"_m_s", NULL, "m/s", NULL, 1, 0, 0},
    {"_kg_s", "_l_min_ANR", "kg/s", "l/min ANR", 6e4 / PNEU_RHO_ANR, 0, 0},
    {"_m", "_mm", "m", "mm", 1e3, 0, 0},
    {"_Pa", "_bar", "Pa", "bar", 1e-5, 0, 1},
    {"_K", "_degC", "K", "degC", 1, -273.15, 0},
};

void pneu_unit_out_of(const char *si_unit, int units, int gauge, double p_atm, pneu_unit_out *u) {
  u->name = si_unit ? si_unit : "";
  u->scale = 1, u->offset = 0, u->zero = 0, u->gauge = 0;
  if (units != PNEU_UNITS_ENGINEERING || !si_unit) return;
  for (size_t i = 0; i < sizeof suffix / sizeof suffix[0]; ++i) {
    if (strcmp(si_unit, suffix[i].unit) != 0 || !suffix[i].eng) continue;
    u->gauge = gauge && suffix[i].pressure;
    u->name = u->gauge ? "bar gauge" : suffix[i].name;
    u->scale = suffix[i].scale;
    u->offset = suffix[i].offset;
    u->zero = u->gauge ? p_atm : 0;
    return;
  }
}

int pneu_unit_out_name(const char *si_name, int units, int gauge, char *out, size_t size) {
  pneu_unit_out u;
  return pneu_unit_out_named(si_name, units, gauge, 0, out, size, &u);
}

static int ends_with(const char *s, size_t n, const char *suf);

int pneu_unit_out_named(const char *si_name, int units, int gauge, double p_atm, char *out,
                        size_t size, pneu_unit_out *u) {
  const size_t n = strlen(si_name);
  pneu_unit_out_of(NULL, PNEU_UNITS_SI, 0, 0, u);
  for (size_t i = 0; units == PNEU_UNITS_ENGINEERING && i < sizeof suffix / sizeof suffix[0];
       ++i) {
    if (!ends_with(si_name, n, suffix[i].si)) continue;
    if (!suffix[i].eng) break; /* shown in SI */
    double scale, offset;
    int g;
    if (!pneu_eng_column(si_name, gauge, out, size, &scale, &offset, &g)) return -1;
    pneu_unit_out_of(suffix[i].unit, units, gauge, p_atm, u);
    return 0;
  }
  for (size_t i = 0; i < sizeof suffix / sizeof suffix[0]; ++i) /* the SI unit's name */
    if (ends_with(si_name, n, suffix[i].si)) {
      u->name = suffix[i].unit;
      break;
    }
  const int w = snprintf(out, size, "%s", si_name);
  return w < 0 || (size_t)w >= size ? -1 : 0;
}

double pneu_unit_out_value(const pneu_unit_out *u, double si) {
  return (si - u->zero) * u->scale + u->offset;
}

double pneu_unit_out_si(const pneu_unit_out *u, double shown) {
  return (shown - u->offset) / u->scale + u->zero;
}

static int ends_with(const char *s, size_t n, const char *suf) {
  const size_t k = strlen(suf);
  return n > k && strcmp(s + n - k, suf) == 0;
}

int pneu_eng_column(const char *si, int gauge, char *eng, size_t size, double *scale,
                    double *offset, int *is_gauge) {
  const size_t n = strlen(si);
  for (size_t i = 0; i < sizeof suffix / sizeof suffix[0]; ++i) {
    if (!ends_with(si, n, suffix[i].si)) continue;
    if (!suffix[i].eng) return 0;
    const int g = gauge && suffix[i].pressure;
    const int w = snprintf(eng, size, "%.*s%s%s", (int)(n - strlen(suffix[i].si)), si,
                           suffix[i].eng, g ? "g" : "");
    if (w < 0 || (size_t)w >= size) return 0;
    *scale = suffix[i].scale;
    *offset = suffix[i].offset;
    *is_gauge = g;
    return 1;
  }
  return 0;
}

int pneu_eng_column_si(const char *eng, char *si, size_t size, double *scale, double *offset,
                       int *is_gauge) {
  const size_t n = strlen(eng);
  for (size_t i = 0; i < sizeof suffix / sizeof suffix[0]; ++i) {
    if (!suffix[i].eng) continue;
    for (int g = 0; g <= suffix[i].pressure; ++g) {
      char suf[24];
      snprintf(suf, sizeof suf, "%s%s", suffix[i].eng, g ? "g" : "");
      if (!ends_with(eng, n, suf)) continue;
      const int w = snprintf(si, size, "%.*s%s", (int)(n - strlen(suf)), eng, suffix[i].si);
      if (w < 0 || (size_t)w >= size) return 0;
      *scale = suffix[i].scale;
      *offset = suffix[i].offset;
      *is_gauge = g;
      return 1;
    }
  }
  return 0;
}
