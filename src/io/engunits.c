/*
 * The engineering unit set of trace columns (`--units engineering`, issue 27): the column's
 * SI unit suffix becomes the engineering one, by the display units of the parameter table
 * (src/circuit/display.c: m -> mm, Pa -> bar) and two for the trace: K -> degC and a mass flow
 * kg/s -> l/min ANR (ISO 8778 normal litres, PNEU_RHO_ANR = 1.185 kg/m^3). Pressures are bar
 * absolute ("p1_bar") or bar gauge ("p1_barg", relative to the run's gas.p_atm, which the file
 * then carries as the column p_atm_bar). Time, speeds, accelerations, forces, the stage and
 * the mode stay SI.
 */
#include "io/engunits.h"

#include <stdio.h>
#include <string.h>

#include "pneudrive/gas.h" /* PNEU_RHO_ANR */

static const struct {
  const char *si, *eng; /* suffixes; eng NULL: kept in SI */
  double scale, offset;
  int pressure;
} suffix[] = {
    /* longest first: "_m_s" is a speed, not metres */
    {"_m_s2", NULL, 1, 0, 0},
    {"_m_s", NULL, 1, 0, 0},
    {"_kg_s", "_l_min_ANR", 6e4 / PNEU_RHO_ANR, 0, 0},
    {"_m", "_mm", 1e3, 0, 0},
    {"_Pa", "_bar", 1e-5, 0, 1},
    {"_K", "_degC", 1, -273.15, 0},
};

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
