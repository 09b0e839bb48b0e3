/* Private: the compiled unit table of src/io/units.c, for its test (tests/test_units.c). */
#ifndef PNEU_IO_UNITS_H
#define PNEU_IO_UNITS_H

#include <stddef.h>

#include "pneudrive/export.h"
#include "pneudrive/status.h"

/* The number of compiled units; entry i's unit text (and *si its SI unit), NULL past the end. */
size_t pneu_units_table_size(void);
const char *pneu_units_table_entry(size_t i, const char **si);
/* 1 and *out if `unit` converts to `si` by the compiled table (or is `si` itself), else 0. */
int pneu_units_table_convert(const char *unit, const char *si, double value, double *out);
/* 1 once the udunits2 XML database has been read in this process. */
int pneu_units_database_loaded(void);

/* pneu_units_convert with sim.pressure_reference: as_gauge (1: gauge) makes a pressure
 * (gauge_ok) that carries no gauge or absolute mark of its own, a bare number included, gauge.
 * Exported to the layers above (fit's command-line bounds, src/fit/space.c). */
PNEU_LAYER_API pneu_status pneu_units_convert_as(const char *text, const char *si_unit,
                                                 int gauge_ok, int as_gauge, double p_atm,
                                                 double *out, pneu_error *err);

/* The unit of a "<number> <unit>" text as the affine map its values take to SI, si = a·v + b
 * (b holds p_atm for a gauge unit) and the unit as typed in shown ("psig", "bar gauge"); 0 if
 * the text has no unit or it does not convert. */
int pneu_units_map(const char *text, const char *si_unit, int gauge_ok, int as_gauge,
                   double p_atm, double *a, double *b, char *shown, size_t size);

#endif
