/*
 * Rows of parameter tables (pneu_param_info) at an offset of the caller's choosing: the drive's
 * table (src/circuit/params.c, offsets in pneu_params) and the fragments a component type
 * declares for its own instances (keys relative to the instance, offsets in the type's
 * parameter struct: restriction.c, checkvalve.c, line.c, body.c, brake.c; docs/extending.md). One definition of a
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

/* The brake types' names (pneu_brake_type), NULL-terminated (params.c). */
extern const char *const pneu_brake_type_names[];

#define PNEU_CAR_(base, f) ((base) + offsetof(pneu_carriage_params, f))
#define PNEU_BRK_(base, f) ((base) + offsetof(pneu_brake_params, f))

/* The carriage (a body, pneu_carriage_params at offset base) under key prefix pfx ("carriage.",
 * ""): mass, external force, friction, initial position, end stops, eq. (1). */
#define PNEU_CARRIAGE_ROWS(pfx, base)                                                              \
  PNEU_ROW_REAL(pfx "mass", PNEU_CAR_(base, mass), 6, 1e-3, 1e4, 0, "kg", "m", "(1)", "listing",  \
      "moving mass"),                                                                             \
  PNEU_ROW_REAL(pfx "F_ext", PNEU_CAR_(base, F_ext), 20, -1e5, 1e5, 0, "N", "F_вн", "(1)",        \
      "listing", "constant external force, acting against the stroke (towards x = 0)"),           \
  PNEU_ROW_REAL(pfx "k_visc", PNEU_CAR_(base, k_visc), 320, 0, 1e6, 0, "N.s/m", "k_вт", "(1)",    \
      "listing", "viscous friction coefficient"),                                                 \
  PNEU_ROW_REAL(pfx "F_coulomb", PNEU_CAR_(base, F_coulomb), 29.4, 0, 1e5, 0, "N", "F_тр",        \
      "(1)", "identified", "kinetic (Coulomb) friction force"),                                   \
  PNEU_ROW_REAL(pfx "F_static", PNEU_CAR_(base, F_static), 38, 0, 1e5, 0, "N", "", "(1)",         \
      "identified", "static (breakaway) friction force, >= F_coulomb"),                           \
  PNEU_ROW_REAL(pfx "x_init", PNEU_CAR_(base, x_init), 0, 0, 10, 0, "m", "x(0)", "Fig. 5",        \
      "listing", "initial position (resting against the stop if F_ext pushes it there)"),         \
  PNEU_ROW_REAL(pfx "stop_stiffness", PNEU_CAR_(base, stop_stiffness), 5e5, 1e3, 1e10, 0, "N/m",  \
      "c_пр", "Fig. 5", "listing", "end-stop stiffness outside 0 <= x <= L"),                     \
  PNEU_ROW_REAL(pfx "stop_damping", PNEU_CAR_(base, stop_damping), 2000, 0, 1e7, 0, "N.s/m", "",  \
      "Fig. 5", "assumed", "end-stop damping while in contact")

/* The brake ПЦ2/ПЦ3 (pneu_brake_params at offset base) under key prefix pfx ("brake.", ""),
 * eqs. (1)-(3). */
#define PNEU_BRAKE_ROWS(pfx, base)                                                                 \
  PNEU_ROW_ENUM(pfx "type", PNEU_BRK_(base, type), 0, pneu_brake_type_names, "α", "(1)-(3)",      \
      "listing", "pressure-applied (listing F_т = k_т·P5·S_т) or spring-applied (eqs. 2-3)"),     \
  PNEU_ROW_REAL(pfx "bore", PNEU_BRK_(base, bore), 0.04, 1e-3, 1, 0, "m", "D_т", "(3)",           \
      "listing", "brake piston diameter, S_т = π D_т²/4"),                                        \
  PNEU_ROW_REAL(pfx "k_t", PNEU_BRK_(base, k_t), 0.4, 0, 10, 0, "1", "k_т", "Fig. 5", "listing",  \
      "pressure-applied brake: force per unit of gauge pressure force"),                          \
  PNEU_ROW_REAL(pfx "mu", PNEU_BRK_(base, mu), 0.4, 0, 2, 0, "1", "μ", "(2)", "assumed",          \
      "spring-applied brake: pad friction ratio"),                                                \
  PNEU_ROW_REAL(pfx "spring_rate", PNEU_BRK_(base, spring_rate), 2e5, 0, 1e9,                     \
      PNEU_RANGE_MIN_OPEN, "N/m", "c_пр.т", "(2)-(3)", "assumed",                                 \
      "spring-applied brake: spring rate"),                                                       \
  PNEU_ROW_REAL(pfx "x0", PNEU_BRK_(base, x0), 0.00314, 0, 0.1, PNEU_RANGE_MIN_OPEN, "m",         \
      "x_0т", "(2)-(3)", "assumed",                                                               \
      "spring-applied brake: spring free position (force c(x_0т - x_т))"),                        \
  PNEU_ROW_REAL(pfx "gap", PNEU_BRK_(base, gap), 0.001, 1e-5, 0.05, 0, "m", "", "(3)",            \
      "assumed", "spring-applied brake: pad travel from contact to the released stop"),           \
  PNEU_ROW_REAL(pfx "piston_mass", PNEU_BRK_(base, piston_mass), 0.05, 1e-4, 10, 0, "kg", "m_т",  \
      "(3)", "assumed", "spring-applied brake: piston mass"),                                     \
  PNEU_ROW_REAL(pfx "k_visc", PNEU_BRK_(base, k_visc), 50, 0, 1e6, 0, "N.s/m", "k_вт.т", "(3)",   \
      "assumed", "spring-applied brake: piston viscous friction"),                                \
  PNEU_ROW_REAL(pfx "F_ext", PNEU_BRK_(base, F_ext), 0, -1e4, 1e4, 0, "N", "F_вн.т", "(3)",       \
      "assumed", "spring-applied brake: external force on the piston (towards release)"),         \
  PNEU_ROW_REAL(pfx "volume", PNEU_BRK_(base, volume), 8e-6, 1e-9, 0.1, 0, "m^3", "W_5", "(16)",  \
      "assumed", "control channel and brake chambers volume"),                                    \
  PNEU_ROW_REAL(pfx "p_engage", PNEU_BRK_(base, p_engage), 5000, 0, 1e6, PNEU_RANGE_MIN_OPEN,     \
      "Pa", "", "(1)", "assumed", "pressure-applied brake: gauge P5 above which α = 1")

/* The fragments of the types whose instances carry their own parameters (restriction.c,
 * checkvalve.c, line.c, relief.c). */
extern const pneu_param_info pneu_restriction_frag[], pneu_muffler_frag[],
    pneu_check_throttle_frag[], pneu_line_frag[], pneu_relief_frag[], pneu_body_frag[],
    pneu_brake_frag[];
extern const size_t pneu_restriction_nfrag, pneu_muffler_nfrag, pneu_check_throttle_nfrag,
    pneu_line_nfrag, pneu_relief_nfrag, pneu_body_nfrag, pneu_brake_nfrag;

/* The fragments of the reservoir types and the defaults that follow the drive (reservoir.c). */
extern const pneu_param_info pneu_reservoir_frag[], pneu_atmosphere_frag[];
extern const size_t pneu_reservoir_nfrag, pneu_atmosphere_nfrag;
struct pneu_comp_type;
void pneu_reservoir_own_defaults(const struct pneu_comp_type *t, const pneu_params *p, void *own);

#endif
