/**
 * @file io.h
 * Parameter files (JSON, with unit strings), overrides, result writers. No physics here.
 */
#ifndef PNEUDRIVE_IO_H
#define PNEUDRIVE_IO_H

#include <stdio.h>

#include "pneudrive/export.h"
#include "pneudrive/params.h"
#include "pneudrive/sim.h"
#include "pneudrive/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/**
 * Load a JSON parameter file over the defaults in p (p should hold defaults or a previous load).
 * Strict: unknown or duplicate keys, wrong types, values out of range, bad or wrong-dimension
 * units are errors. A value is a number (SI) or a string "<number> <unit>" parsed with udunits2,
 * e.g. "6 bar", "40 mm", "20 degC", "320 N.s/m"; pressures are absolute, "5 bar gauge" adds p_a.
 * Enums are strings; tables are [[x, y], ...]. Messages have the form
 *   FILE:LINE:COL: KEY: VALUE is out of range [MIN, MAX] UNIT
 * The result is validated (pneu_params_validate) before returning.
 */
PNEU_API pneu_status pneu_params_load_file(pneu_params *p, const char *path, pneu_error *err);

/** Same for a JSON text held in memory; `name` is used as the file name in messages. */
PNEU_API pneu_status pneu_params_load_string(pneu_params *p, const char *text, size_t len,
                                             const char *name, pneu_error *err);

/**
 * Apply one override "key.path=value" (value as in a file: number, "40 mm", enum name, or a
 * JSON table). Messages name "--set key.path". Does not validate cross-parameter consistency;
 * call pneu_params_validate after the last override.
 */
PNEU_API pneu_status pneu_params_set(pneu_params *p, const char *assignment, pneu_error *err);

/**
 * Convert "<number> <unit>" to the SI unit `si_unit` (udunits2). Returns PNEU_EUNIT with a
 * message naming the expected unit if the dimension differs. `gauge_ok`: accept a trailing
 * "gauge" for pressures (adds p_atm).
 */
PNEU_API pneu_status pneu_units_convert(const char *text, const char *si_unit, int gauge_ok,
                                        double p_atm, double *out, pneu_error *err);

/** Write s as a JSON string literal (quotes, escapes; UTF-8 passed through) to f: 0 on success,
 * -1 on a write error. For programs that write JSON next to the library's (e.g. a listing). */
PNEU_API int pneu_json_put_string(FILE *f, const char *s);

/**
 * Copy len bytes of `in` for a one-line message: newline, carriage return and tab as \n, \r,
 * \t, other control characters and bytes that are not valid UTF-8 as \xNN, the rest as is.
 * out receives at most size - 1 bytes and a NUL (cut between characters, never inside an
 * escape); returns out.
 */
PNEU_API char *pneu_text_escape(const char *in, size_t len, char *out, size_t size);

/** 1 if the len bytes at `in` are valid UTF-8 without control characters (need no escape). */
PNEU_API int pneu_text_is_clean(const char *in, size_t len);

/**
 * Rewrite the parameter file `path` in the current form to `out`: a file without a "netlist"
 * section gets the reference netlist of its control.level and strategy written out (what the
 * engine builds for it: the article's drive, data/netlist/NAME.json, docs/model.md §10),
 * everything else is kept as written (values, units, comments, order); a netlist that joins the
 * article's reservoirs Pm, Pa without declaring them gets them declared first (the
 * compatibility rule, docs/model.md); one that declares none of
 * the parts that set openings gets them written out (the article's R1, R2, R3, SA, PLC it had
 * implicitly, docs/extending.md); and the instance form: a component that takes its parameters
 * from a group kept for old files (valve.muffler1-4, valve.dr1/dr2, line.feed/drain/line3/line4)
 * carries them inline (SI), and the group leaves the file. The file is loaded and validated
 * first (located errors). *converted (may be NULL) is 1 if a netlist section was added, else
 * the sum of 2 (reservoirs were declared in the file's netlist), 4 (components were given their
 * parameters inline) and 8 (the parts it had implicitly were written out); 0 if it was kept as
 * it was.
 */
PNEU_API pneu_status pneu_params_convert(const char *path, FILE *out, int *converted,
                                         pneu_error *err);

/**
 * Write the parameter file `path` to `out` edited to p, as tune and fit -o do: every value of p
 * that differs from what the file gives (loaded alone) is replaced where it stands in the unit
 * it was written in ("310 mm" -> "314.437 mm", a bare SI number stays one), a key the file does
 * not give is added at the head of its section in its display unit; every other byte (comments,
 * layout, order) is kept. The edited text is read back and must give p (reals within 1e-12
 * relative). *edited (may be NULL): the number of values changed. PNEU_EINVAL if p's netlist
 * differs from the file's (then write the whole file, pneu_params_write_json).
 */
PNEU_API pneu_status pneu_params_edit_file(const char *path, const pneu_params *p, FILE *out,
                                           int *edited, pneu_error *err);

/** Write p as a complete JSON parameter file (SI numbers, enum names). */
PNEU_API pneu_status pneu_params_write_json(const pneu_params *p, FILE *f, pneu_error *err);

/**
 * Write a trace as CSV (header with unit-carrying names, one row per sample) to `path`
 * atomically: a temporary file in the same directory is written, flushed and renamed, so a
 * failure never leaves a partial file nor clobbers an existing one.
 */
PNEU_API pneu_status pneu_trace_write_csv(const pneu_trace *tr, const char *path, pneu_error *err);

/** Unit sets of the outputs (`--units`): SI, or engineering (mm, bar, degC, l/min ANR). */
typedef enum pneu_unit_set { PNEU_UNITS_SI = 0, PNEU_UNITS_ENGINEERING = 1 } pneu_unit_set;

/** A quantity's unit in an output's unit set (pneu_unit_out_of): shown = (si - zero)·scale +
 * offset; gauge: a pressure relative to zero = p_atm. */
typedef struct pneu_unit_out {
  const char *name; /**< "mm", "bar", "bar gauge", "degC", "l/min ANR", or the SI unit itself */
  double scale, offset, zero;
  int gauge;
} pneu_unit_out;

/**
 * The unit SI unit `si_unit` (udunits text: "m", "Pa", "K", "kg/s", "m/s", ...) is shown in, in
 * unit set `units` (pneu_unit_set): SI shows it as it is; engineering shows m in mm, Pa in bar
 * (absolute, or with gauge relative to p_atm [Pa]), K in degC and kg/s in l/min ANR, and every
 * other unit as it is. The one table behind the trace CSV's engineering columns too
 * (src/io/engunits.c).
 */
PNEU_API void pneu_unit_out_of(const char *si_unit, int units, int gauge, double p_atm,
                               pneu_unit_out *u);
/** The name of a unit-carrying SI name ("x_m", "p1_Pa", "x_end_m") in unit set `units`:
 * "x_mm", "p1_bar" or with gauge "p1_barg", "x_end_mm"; the name itself if it is shown in SI
 * there (time, speeds, forces) or in SI. 0, or -1 if out does not hold it. */
PNEU_API int pneu_unit_out_name(const char *si_name, int units, int gauge, char *out,
                                size_t size);
/** pneu_unit_out_name and the conversion of its value into *u (u->name the unit: "mm", "bar
 * gauge", or the SI unit "m/s" of a name shown in SI; "" if the name carries no known unit). */
PNEU_API int pneu_unit_out_named(const char *si_name, int units, int gauge, double p_atm,
                                 char *out, size_t size, pneu_unit_out *u);
/** An SI value in the unit u; and back (pneu_unit_out_si(u, pneu_unit_out_value(u, x)) == x to
 * rounding). */
PNEU_API double pneu_unit_out_value(const pneu_unit_out *u, double si);
PNEU_API double pneu_unit_out_si(const pneu_unit_out *u, double shown);

/**
 * pneu_trace_write_csv in the unit set `units`: engineering renames and converts the columns
 * in m (x_mm), Pa (p1_bar absolute, or with gauge p1_barg relative to p_atm, which a column
 * p_atm_bar then gives on every row), K (T1_degC) and kg/s (G1_l_min_ANR); time, speeds,
 * forces, stage and mode stay SI. pneu_trace_read_csv reads either back to SI.
 */
PNEU_API pneu_status pneu_trace_write_csv_units(const pneu_trace *tr, const char *path,
                                                int units, int gauge, double p_atm,
                                                pneu_error *err);

#ifdef __cplusplus
}
#endif
#endif
