/**
 * @file output.h
 * Results people can look at: a Fig. 6-style figure (PLplot, cairo devices; the charts of a
 * sweep and a robustness study: study_plot.h), a MATLAB v5 file
 * (matio), reading back a CSV trace, a documented example parameter file, and the atomic-write
 * helper they all use. No physics here; nothing is printed.
 *
 * Every writer is atomic: the file is written to a temporary file in the target's directory and
 * renamed over the target only when complete and synced, so a failure leaves no partial file
 * and never clobbers an existing one; an output transaction (pneu_output_begin) commits several
 * files together. Messages are one line and name the file.
 */
#ifndef PNEUDRIVE_OUTPUT_H
#define PNEUDRIVE_OUTPUT_H

#include <stdio.h>

#include "pneudrive/export.h"
#include "pneudrive/params.h"
#include "pneudrive/report.h"
#include "pneudrive/sim.h"
#include "pneudrive/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---- atomic files ------------------------------------------------------------------------ */

/** A writer of file contents; returns PNEU_OK or a status with err filled. */
typedef pneu_status (*pneu_file_writer)(FILE *f, void *ctx, pneu_error *err);

/**
 * Write `path` atomically: `write` fills a temporary file ".NAME.pneudrive-PID.XXXXXX" in the
 * directory of the file to be replaced, which is then flushed, synced, closed (each checked)
 * and renamed over it (or, in a transaction, kept for pneu_output_commit). On failure the
 * temporary file is removed and an existing `path` is left untouched. If `path` is a symbolic
 * link, the file it names is replaced (atomically, in that file's directory) and the link is
 * kept. An existing target that is not a regular file (directory, FIFO, device) is refused.
 */
PNEU_API pneu_status pneu_file_write_atomic(const char *path, pneu_file_writer write, void *ctx,
                                            pneu_error *err);

/**
 * The checks of a write, made without writing: `path` is not empty, does not name a directory
 * or an existing non-regular file, and the directory of the file it would replace (symbolic
 * links followed) exists and is writable. Message: "PATH: cannot write: why".
 */
PNEU_API pneu_status pneu_output_check(const char *path, pneu_error *err);

/**
 * 1 if a and b name the same file: the same device and inode once symbolic links (also those of
 * the last component, as a write follows them) and ".." are resolved. A path that does not exist
 * yet is identified by its directory's device and inode and its name, so "out.csv",
 * "./out.csv" and "/abs/dir/out.csv" are one file before it exists too.
 */
PNEU_API int pneu_file_same(const char *a, const char *b);

/* ---- output transactions ------------------------------------------------------------------ */

/**
 * Begin an output transaction: until pneu_output_commit or pneu_output_abort, every atomic
 * writer of this library (CSV, MAT, JSON report, plots, pneu_file_write_atomic) writes and syncs
 * its temporary file but does not rename it, so that the outputs of one command replace the old
 * ones only once all of them have been written. Process-wide, not nested; call the writers of a
 * transaction from one thread. At most 16 files per transaction.
 */
PNEU_API void pneu_output_begin(void);

/**
 * Rename every file written since pneu_output_begin onto its target, in the order written, and
 * end the transaction. If a rename fails, the later files are removed unrenamed and the message
 * says which outputs were already replaced and which were left as they were.
 */
PNEU_API pneu_status pneu_output_commit(pneu_error *err);

/** End the transaction removing every file written since pneu_output_begin (targets untouched). */
PNEU_API void pneu_output_abort(void);

/**
 * Remove every temporary file currently being written or waiting for a commit; returns how many
 * were removed. Async-signal-safe (only unlink(2)): meant for a SIGINT/SIGTERM/SIGHUP handler
 * that then re-raises the signal. The leftovers of a process killed outright (SIGKILL) are
 * removed by the next write into their directory, once their process is gone.
 */
PNEU_API int pneu_output_remove_temporaries(void);

/* ---- plots ------------------------------------------------------------------------------- */

/** Plot file formats, chosen from the file name's extension. */
typedef enum pneu_plot_format {
  PNEU_PLOT_NONE = -1, /**< unknown extension */
  PNEU_PLOT_PNG = 0,   /**< .png, PLplot device pngcairo */
  PNEU_PLOT_SVG = 1,   /**< .svg, PLplot device svg (text as <text>) */
  PNEU_PLOT_PDF = 2    /**< .pdf, PLplot device pdfcairo */
} pneu_plot_format;

/** Format of a plot file name by its extension (case-insensitive); PNEU_PLOT_NONE if unknown. */
PNEU_API pneu_plot_format pneu_plot_format_of(const char *path);

/** Figure options. Zero sizes take the defaults. */
typedef struct pneu_plot_options {
  int width;         /**< PNG/SVG: pixels (default 1600); PDF: points (default 842, A4 landscape) */
  int height;        /**< PNG/SVG: pixels (default 1200); PDF: points (default 595) */
  const char *title; /**< figure title (NULL: none) */
  int background_only; /**< 1: draw nothing but the page (a blank reference image, for tests) */
  const char *labels;  /**< if not NULL: a file to write the boxes of the figure's text to, one
                            a line (kind frame/in/out/legend, frame, x0 y0 x1 y1 as page
                            fractions, y up, and the text): what a layout check reads */
  /** Fig. 6's axes: 0 (default, also for PNEU_UNITS_SI) the article's figure units (positions
   * in mm, pressures in bar absolute, temperatures in K); PNEU_UNITS_ENGINEERING (pneudrive/io.h)
   * the engineering set's: pressures in bar gauge relative to p_atm [Pa] if gauge, temperatures
   * in degC. Each axis's title names its unit. */
  int units, gauge;
  double p_atm;
} pneu_plot_options;

/** Default options: sizes 0 (format defaults), no title. */
PNEU_API void pneu_plot_default_options(pneu_plot_options *opt);

/**
 * Draw the cycle like the article's Fig. 6: four panels on a shared time axis,
 * (a) carriage position [mm] (left axis) and speed [m/s] (right axis),
 * (b) pressures P1-P5 [bar, absolute], (c) temperatures T1, T2 [K],
 * (d) spool displacements [mm] (left) and braking force [N] (right);
 * the five stages of `rep` as vertical dashed lines named on every panel, and a legend per
 * panel. `rep` may be NULL: the stages are then analysed with the default options. Columns that
 * are entirely NaN (e.g. missing from a CSV) are left out. The format follows the extension of
 * `path` (.png, .svg, .pdf). Not thread-safe (PLplot keeps global state).
 */
PNEU_API pneu_status pneu_plot_write(const pneu_trace *tr, const pneu_report *rep, const char *path,
                                     const pneu_plot_options *opt, pneu_error *err);

/** Most trajectories pneu_plot_phase draws. */
/** A PNG is drawn in memory (4 bytes a pixel, twice while it is encoded): at most this many
 * pixels W x H (160 MB; e.g. 8000x5000). SVG and PDF are vector pages: their sides alone are
 * bounded (20000). */
#define PNEU_PLOT_MAX_PIXELS 40000000
#define PNEU_PLOT_MAX_TRAJECTORIES 4

/** One trajectory of the phase-plane figure. */
typedef struct pneu_plot_trajectory {
  const pneu_trace *tr; /**< its trace (rows and events) */
  const char *label;    /**< legend text, e.g. "AFE (bang-bang)"; NULL: "trajectory N" */
} pneu_plot_trajectory;

/**
 * pneu_plot_write of tj[0].tr with n - 1 more traces (n = 1..PNEU_PLOT_MAX_TRAJECTORIES)
 * drawn over it in the same panels: each curve of the first that another trace has (a column
 * of the same name), in its colour, dashed for the second trace, long dashes for the third;
 * a line under the title names the traces (their labels, "trace N" if NULL). The stages, the
 * commands' letters and the zoom are the first trace's (`rep`, NULL: analysed); the time
 * axis spans every trace.
 */
PNEU_API pneu_status pneu_plot_write_overlay(const pneu_plot_trajectory *tj, int n,
                                             const pneu_report *rep, const char *path,
                                             const pneu_plot_options *opt, pneu_error *err);

/**
 * The article's Fig. 1 drawn from simulations: (a) the phase plane, speed v [m/s] against
 * position x [mm], of n = 1..PNEU_PLOT_MAX_TRAJECTORIES trajectories, each marked at its
 * commands as its events name them (A the start, B slow down, C closed, D brake, F the
 * bang-bang switch, F1, F2, ... a profile's switches, E at rest); the target x = target and
 * its ±accuracy band as dashed lines (NaN, <= 0: none); below, their time histories (b)
 * position, (c) speed, (d) chamber pressures P1 (solid) and P2 (dashed). Events read back from
 * a CSV (the stage column) name the stage-2 command B; it is drawn as F when chamber 2 is then
 * fed from the supply (G2 < 0: counter-pressure braking). Format from the extension of path;
 * written atomically; not thread-safe (PLplot).
 */
PNEU_API pneu_status pneu_plot_phase(const pneu_plot_trajectory *tj, int n, double target,
                                     double accuracy, const char *path,
                                     const pneu_plot_options *opt, pneu_error *err);

/** A page of text for pneu_plot_document: a heading and lines, each line's cells separated by
 * tabs ('\t') and set in columns that start at tabs[0..ntabs-1] (fractions of the text width,
 * increasing; a cell is cut with "..." where the next column starts). A page that does not
 * fit continues on the next ones ("(continued)"). */
typedef struct pneu_plot_text_page {
  const char *heading;
  const char *const *lines;
  int nlines;
  const double *tabs;
  int ntabs; /**< 1..16 */
  /** If not NULL, a drawing (pneudrive/graph.h: the circuit's, pneu_graph_drawing) the page
   * shows under its heading, scaled to fit, instead of lines. */
  const struct pneu_drawing *drawing;
} pneu_plot_text_page;

/**
 * A PDF document (path must end in .pdf; pdfcairo, A4 landscape by default): the text pages in
 * order, and Fig. 6 of tr (pneu_plot_write; rep may be NULL) before page figure_at (npages:
 * after the last; -1: no figure). Written atomically; not thread-safe (PLplot).
 */
PNEU_API pneu_status pneu_plot_document(const pneu_plot_text_page *pages, int npages,
                                        int figure_at, const pneu_trace *tr,
                                        const pneu_report *rep, const char *path,
                                        const pneu_plot_options *opt, pneu_error *err);

/* The charts of a sweep and of a robustness study: pneudrive/study_plot.h (they take the fitting
 * layer's types, which this header does not include). */

/* ---- MAT files --------------------------------------------------------------------------- */

/**
 * Write a MATLAB v5 file (matio, zlib-compressed) holding
 *   - one double column vector per trace column, named like the CSV header (p1_Pa, v_m_s, ...),
 *   - `units`: a struct with one char field per column (units.p1_Pa = 'Pa'),
 *   - `events`: a 1×n struct array with fields t [s], kind, phase, x [m], v [m/s], what,
 *   - `params` (if p is not NULL): the parameters as a struct nested along the key paths
 *     (params.cylinder.bore), SI doubles, enums as their names, tables as n×2 [x, y] matrices.
 */
PNEU_API pneu_status pneu_trace_write_mat(const pneu_trace *tr, const pneu_params *p,
                                          const char *path, pneu_error *err);

/**
 * pneu_trace_write_mat in the unit set `units` (pneu_unit_set, pneudrive/io.h), as
 * pneu_trace_write_csv_units: engineering names and converts the columns (x_mm, p1_bar or,
 * with gauge, p1_barg relative to p_atm [Pa], T1_degC, G1_l_min_ANR), the units struct gives
 * each one's unit ('mm', 'bar gauge', ...), the events' x is in mm, and a struct `unit_set`
 * states the set, the pressure reference and p_atm; the parameters stay SI. Every file (SI too)
 * carries unit_set.
 */
PNEU_API pneu_status pneu_trace_write_mat_units(const pneu_trace *tr, const pneu_params *p,
                                                const char *path, int units, int gauge,
                                                double p_atm, pneu_error *err);

/** Name of an event kind as stored in MAT files ("command", "brake", ...); "?" if unknown. */
PNEU_API const char *pneu_event_kind_name(int kind);

/* ---- reading a CSV trace ----------------------------------------------------------------- */

/**
 * Read a CSV written by pneu_trace_write_csv into tr (cleared first). The header's names are
 * mapped to columns with pneu_column_find, a netlist's extra chamber columns ("p<id>_Pa",
 * "T<id>_K", pneu_column_derive) kept after them; other names are skipped, missing columns NaN,
 * `time_s` is required and must not decrease. The events are recovered from the `stage`
 * column: an A command at the first row, a command (B, C, D) or the stop wherever the stage
 * changes. Messages have the form FILE:LINE: what is wrong.
 */
PNEU_API pneu_status pneu_trace_read_csv(pneu_trace *tr, const char *path, pneu_error *err);
/** pneu_trace_read_csv of at most max_rows data rows: a longer file is refused (PNEU_ELIMIT,
 * naming the line) before the rows beyond are held (plot: issue 21, a 1.5 M-row CSV took
 * 323 MB; a row costs about 185 bytes). */
PNEU_API pneu_status pneu_trace_read_csv_max(pneu_trace *tr, const char *path, size_t max_rows,
                                             pneu_error *err);

/* ---- documented example parameter file ---------------------------------------------------- */

/**
 * Write p as a complete parameter file in which every value is accompanied by a sibling
 * comment key "_<name>" (the loader ignores keys starting with "_") holding its description,
 * unit, allowed range, the article's symbol and equation, and the source of the default.
 * Dimensional values are written as "<number> <unit>" strings in the SI unit of the table
 * (exact: they load back to the same doubles), enums by name, tables as [[x, y], ...] in SI.
 */
PNEU_API pneu_status pneu_params_write_example(const pneu_params *p, FILE *f, pneu_error *err);

#ifdef __cplusplus
}
#endif
#endif
