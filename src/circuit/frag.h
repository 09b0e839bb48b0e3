/*
 * Rows of parameter tables (pneu_param_info) at an offset of the caller's choosing: the drive's
 * table (src/circuit/params.c, offsets in pneu_params) and the fragments a component type
 * declares for its own instances (keys relative to the instance, offsets in the type's
 * parameter struct: restriction.c, checkvalve.c; docs/extending.md). One definition of a
 * restriction's rows serves both, so their units, ranges and defaults cannot differ.
 */
#ifndef PNEU_CIRCUIT_FRAG_H
#define PNEU_CIRCUIT_FRAG_H

#include <stddef.h>

#include "pneudrive/params.h"

/* The flow laws' names (pneu_flow_law), NULL-terminated (params.c). */
extern const char *const pneu_flow_law_names[];

#define PNEU_ROW_REAL(key, off, def, lo, hi, fl, unit, sym, eq, src, desc) \
  {key, PNEU_PARAM_REAL, off, def, lo, hi, fl, unit, sym, eq, src, desc, NULL, 0, NULL}
#define PNEU_ROW_ENUM(key, off, def, names, sym, eq, src, desc) \
  {key, PNEU_PARAM_ENUM, off, def, 0, 0, 0, "", sym, eq, src, desc, names, 0, NULL}

/* A restriction (pneu_restriction at offset base) under key prefix pfx ("valve.supply.", "",
 * "throttle."): law, nominal diameter, ξ, ISO C and b, discharge coefficient, laminar ratio,
 * datasheet nominal flow. */
#define PNEU_RESTRICTION_ROWS(pfx, base, d_, dsym, dsrc, xi_, xisym, xisrc, what)                \
  PNEU_ROW_ENUM(pfx "law", (base) + offsetof(pneu_restriction, law), 0, pneu_flow_law_names, "", \
                "(12)-(16)", "article", "flow law of the " what),                                \
  PNEU_ROW_REAL(pfx "d", (base) + offsetof(pneu_restriction, d), d_, 0, 0.1, 0, "m", dsym,       \
                "(12)-(16)", dsrc, "nominal diameter of the " what " (area π d²/4)"),            \
  PNEU_ROW_REAL(pfx "xi", (base) + offsetof(pneu_restriction, xi), xi_, 1, 1e6, 0, "1", xisym,   \
                "(12)-(16)", xisrc, "resistance coefficient ξ of the " what " (quadratic law)"), \
  PNEU_ROW_REAL(pfx "C", (base) + offsetof(pneu_restriction, C), 1.2e-8 * (d_) * (d_) / 3.6e-5,  \
                0, 1e-5, PNEU_RANGE_MIN_OPEN, "m^3/(s.Pa)", "C", "ISO 6358", "assumed",          \
                "sonic conductance of the " what),                                               \
  PNEU_ROW_REAL(pfx "b", (base) + offsetof(pneu_restriction, b), 0.3, 0, 1, PNEU_RANGE_MAX_OPEN, \
                "1", "b", "ISO 6358", "assumed", "critical pressure ratio of the " what),        \
  PNEU_ROW_REAL(pfx "cd", (base) + offsetof(pneu_restriction, cd), 0.8, 0, 1,                    \
                PNEU_RANGE_MIN_OPEN, "1", "μ", "Saint-Venant", "assumed",                        \
                "discharge coefficient of the " what " (nozzle law)"),                           \
  PNEU_ROW_REAL(pfx "r_lam", (base) + offsetof(pneu_restriction, r_lam), 0.999, 0.9, 1,          \
                PNEU_RANGE_MAX_OPEN, "1", "", "", "assumed",                                     \
                "pressure ratio above which the flow of the " what                               \
                " is linearised (laminar zone)"),                                                \
  PNEU_ROW_REAL(pfx "qn", (base) + offsetof(pneu_restriction, qn), 0, 0, 1, 0, "m^3/s", "q_nN",  \
                "ISO 6358", "assumed",                                                           \
                "datasheet nominal flow of the " what " (6 -> 5 bar gauge, ANR, e.g. 500 "       \
                "l/min); if > 0 it sets C (law iso6358)")

/* A pneumatic line (pneu_line_params at offset base, src/circuit/line.c) under key prefix pfx
 * ("line.feed.", ""): length, inner diameter, wall roughness, segments (a whole number). `of`
 * ends each description ("" or " distributor → chamber 1"). */
#define PNEU_LINE_ROWS(pfx, base, of)                                                           \
  PNEU_ROW_REAL(pfx "length", (base) + offsetof(pneu_line_params, length), 0, 0, 100, 0, "m",   \
                "L_л", "", "assumed",                                                           \
                "length of the line" of " (0: no line, its ends are one node)"),                \
  PNEU_ROW_REAL(pfx "d", (base) + offsetof(pneu_line_params, d), 0.006, 1e-4, 0.1, 0, "m",      \
                "d_л", "", "assumed", "inner diameter of the line" of),                         \
  PNEU_ROW_REAL(pfx "roughness", (base) + offsetof(pneu_line_params, roughness), 1.5e-6, 0,     \
                0.01, 0, "m", "ε", "", "assumed",                                               \
                "absolute wall roughness of the line" of " (drawn tube, plastic hose: 1.5 µm)"), \
  {pfx "segments", PNEU_PARAM_REAL, (base) + offsetof(pneu_line_params, segments), 8, 1,        \
   PNEU_LINE_MAX_SEGMENTS, 0, "1", "N", "", "assumed",                                          \
   "number of lumped segments (cells) of the line" of ", a whole number", NULL,                 \
   PNEU_PARAM_WHOLE, NULL}

/* The fragments of the types whose instances carry their own parameters (restriction.c,
 * checkvalve.c, line.c, relief.c). */
extern const pneu_param_info pneu_restriction_frag[], pneu_muffler_frag[],
    pneu_check_throttle_frag[], pneu_line_frag[], pneu_relief_frag[];
extern const size_t pneu_restriction_nfrag, pneu_muffler_nfrag, pneu_check_throttle_nfrag,
    pneu_line_nfrag, pneu_relief_nfrag;

/* The fragments of the reservoir types and the defaults that follow the drive (reservoir.c). */
extern const pneu_param_info pneu_reservoir_frag[], pneu_atmosphere_frag[];
extern const size_t pneu_reservoir_nfrag, pneu_atmosphere_nfrag;
struct pneu_comp_type;
void pneu_reservoir_own_defaults(const struct pneu_comp_type *t, const pneu_params *p, void *own);

#endif
