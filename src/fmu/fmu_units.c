/*
 * The FMU's unit conversion: none. resources/params.json holds SI numbers only (`pneudrive fmu`
 * converts every "<number> <unit>" of the exported file when it writes them), so the parameter
 * reader never needs udunits2 inside the FMU; this definition takes the place of the core
 * library's (src/io/units.c) when the FMU is linked, so that neither udunits2 nor expat (nor
 * their unit database) is part of the binary (docs/fmu.md, "A portable binary"). A unit string
 * in the file (one edited by hand) is refused with a message naming it.
 */
#include "io/units.h"
#include "pneudrive/io.h"

pneu_status pneu_units_convert(const char *text, const char *si_unit, int gauge_ok,
                               double p_atm, double *out, pneu_error *err) {
  (void)gauge_ok;
  (void)p_atm;
  (void)out;
  return pneu_error_set(err, PNEU_EUNIT,
                        "\"%.60s\": the FMU reads SI numbers only (here in %s), not unit strings: "
                        "export the file again with pneudrive fmu",
                        text ? text : "", si_unit && *si_unit ? si_unit : "1");
}

/* The loader's variants (src/io/units.h), also without udunits2: the same refusal, no unit. */
pneu_status pneu_units_convert_as(const char *text, const char *si_unit, int gauge_ok,
                                  int as_gauge, double p_atm, double *out, pneu_error *err) {
  (void)as_gauge;
  return pneu_units_convert(text, si_unit, gauge_ok, p_atm, out, err);
}

int pneu_units_map(const char *text, const char *si_unit, int gauge_ok, int as_gauge,
                   double p_atm, double *a, double *b, char *shown, size_t size) {
  (void)text, (void)si_unit, (void)gauge_ok, (void)as_gauge, (void)p_atm, (void)a, (void)b;
  (void)shown, (void)size;
  return 0;
}
