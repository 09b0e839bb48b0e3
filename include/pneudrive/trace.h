/**
 * @file trace.h
 * The vocabulary of a recorded run, below the circuit and the solver: the controller phases,
 * the trace columns, the discrete events and the growable trace that holds them (rows of
 * PNEU_COL_COUNT doubles plus the event list). Used by the circuit (which writes rows and
 * events), the solver (which appends them) and the writers (which read them).
 */
#ifndef PNEUDRIVE_TRACE_H
#define PNEUDRIVE_TRACE_H

#include <stddef.h>

#include "pneudrive/export.h"
#include "pneudrive/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Controller phase: which of the PLC's commands A, B, C, D has been issued last. */
typedef enum pneu_phase {
  PNEU_PHASE_ACCEL = 1,   /**< A: supply chamber 1, drain chamber 2 through the open throttle */
  PNEU_PHASE_SLOW = 2,    /**< B: drain throttled (slow-down to positioning speed) */
  PNEU_PHASE_CLOSED = 3,  /**< C: supply and drain closed */
  PNEU_PHASE_BRAKE = 4,   /**< D: brake commanded */
  PNEU_PHASE_STOPPED = 5  /**< carriage at rest with the brake engaged */
} pneu_phase;

/** Columns of a trace, in CSV order. Names carry the unit (see pneu_column_name). */
#define PNEU_COLUMN_MAP(COL)                                  \
  COL(TIME, "time_s", "s", "time")                            \
  COL(X, "x_m", "m", "carriage position x")                   \
  COL(V, "v_m_s", "m/s", "carriage speed v")                  \
  COL(A, "a_m_s2", "m/s^2", "carriage acceleration")          \
  COL(P1, "p1_Pa", "Pa", "chamber 1 pressure P1 (absolute)")  \
  COL(P2, "p2_Pa", "Pa", "chamber 2 pressure P2 (absolute)")  \
  COL(P3, "p3_Pa", "Pa", "jet nozzle 1 pressure P3 (absolute)") \
  COL(P4, "p4_Pa", "Pa", "jet nozzle 2 pressure P4 (absolute)") \
  COL(P5, "p5_Pa", "Pa", "control channel / brake pressure P5 (absolute)") \
  COL(PY, "py_Pa", "Pa", "pilot pressure P_y (absolute)")     \
  COL(T1, "T1_K", "K", "chamber 1 temperature")               \
  COL(T2, "T2_K", "K", "chamber 2 temperature")               \
  COL(FBRAKE, "F_brake_N", "N", "braking force F_т")          \
  COL(FFRIC, "F_fric_N", "N", "carriage friction force (Coulomb + brake)") \
  COL(XS1, "xs1_m", "m", "spool 1 (Р1) displacement")         \
  COL(XS2, "xs2_m", "m", "spool 2 (Р2) displacement")         \
  COL(XS3, "xs3_m", "m", "spool 3 (Р3) displacement")         \
  COL(XS4, "xs4_m", "m", "spool 4 (drain device) displacement") \
  COL(XT, "xt_m", "m", "brake piston position x_т")           \
  COL(G1, "G1_kg_s", "kg/s", "mass flow into chamber 1")      \
  COL(G2, "G2_kg_s", "kg/s", "mass flow out of chamber 2")    \
  COL(STAGE, "stage", "1", "controller phase (1 A, 2 B, 3 C, 4 D, 5 stopped)") \
  COL(MODE, "mode", "1", "carriage mode (0 stick, 1 slip+, 2 slip-)")

typedef enum pneu_column {
#define PNEU_COLUMN_ENUM_(id, name, unit, desc) PNEU_COL_##id,
  PNEU_COLUMN_MAP(PNEU_COLUMN_ENUM_)
#undef PNEU_COLUMN_ENUM_
  PNEU_COL_COUNT
} pneu_column;

/* The columns above are the drive's standard columns: every trace has them first, at these
 * indices, so the report, the fit and readers of saved traces find them by index. A netlist
 * with components beyond the reference ones (a chamber of a line, ...) adds columns after them,
 * derived from its components (pneu_sim_columns): the trace carries its column table
 * (pneu_trace.cols), and the CSV and MAT writers and the plot follow that table. The functions
 * below describe the standard columns only; pneu_trace_column describes any trace's. */
PNEU_API const char *pneu_column_name(int column); /**< e.g. "p1_Pa"; NULL if out of range */
PNEU_API const char *pneu_column_unit(int column); /**< udunits string, e.g. "Pa" */
PNEU_API const char *pneu_column_desc(int column); /**< human description */
PNEU_API int pneu_column_find(const char *name);   /**< index of a column name, -1 if unknown */

/** The plot panel a column is drawn on (pneu_column_info.panel): Fig. 6's four panels. */
typedef enum pneu_panel {
  PNEU_PANEL_NONE = 0,        /**< not plotted */
  PNEU_PANEL_MOTION = 1,      /**< position (left axis, mm) and speed (right axis, m/s) */
  PNEU_PANEL_PRESSURE = 2,    /**< pressures (bar, absolute) */
  PNEU_PANEL_TEMPERATURE = 3, /**< temperatures (K) */
  PNEU_PANEL_SPOOL = 4,       /**< spool displacements (left, mm) and forces (right, N) */
  PNEU_PANEL_COUNT
} pneu_panel;

#define PNEU_COL_MAX 160  /**< most columns a trace has */
#define PNEU_COLUMN_NAME 48 /**< longest column name + 1 */

/** One column of a trace: what it is and how it is plotted. Plain data. */
typedef struct pneu_column_info {
  char name[PNEU_COLUMN_NAME]; /**< CSV/MAT name with the unit, e.g. "p1_Pa", "pL1_3_Pa" */
  char unit[16];               /**< udunits string, e.g. "Pa" */
  char desc[96];               /**< human description */
  char label[48];              /**< plot legend (UTF-8), e.g. "P₁ chamber 1"; "" if not plotted */
  int panel;                   /**< pneu_panel */
  int right;                   /**< 1: on the panel's right axis */
  double scale;                /**< plotted value = scale × column (1e-5: Pa to bar) */
  int color;                   /**< curve colour (0..7) of the standard columns; -1: the next */
} pneu_column_info;

/** The standard column c (0 <= c < PNEU_COL_COUNT) with its plot description; NULL if not. */
PNEU_API const pneu_column_info *pneu_column_std(int c);

/**
 * The column an extra column name stands for, by the rule the engine names them: "p<id>_Pa" a
 * chamber's pressure, "T<id>_K" its temperature (id: letters, digits, '_' and '.'). Fills *out
 * (description, panel) and returns 1; 0 if name is a standard column or follows no rule. Used
 * by readers of saved traces so that a netlist's extra chambers are plotted again.
 */
PNEU_API int pneu_column_derive(const char *name, pneu_column_info *out);

/** Kinds of discrete events recorded during a run. */
typedef enum pneu_event_kind {
  PNEU_EVENT_COMMAND = 0, /**< the PLC issued A, B, C or D (phase field) */
  PNEU_EVENT_BRAKE = 1,   /**< the brake engaged or released (α changed) */
  PNEU_EVENT_FRICTION = 2,/**< carriage stick/slip transition */
  PNEU_EVENT_STOP = 3,    /**< carriage end-stop contact began or ended */
  PNEU_EVENT_SPOOL = 4,   /**< a spool or brake piston reached or left a stop, stuck or slipped */
  PNEU_EVENT_STOPPED = 5, /**< carriage at rest with the brake engaged: the cycle's end */
  PNEU_EVENT_VALVE = 6,   /**< a switched netlist component (a check valve) opened or closed */
  PNEU_EVENT_SIGNAL = 7,  /**< a named signal changed (a sensor switched, a step controller's
                               step: src/circuit/signals.h) */
  PNEU_EVENT_KIND_COUNT   /**< the number of kinds (pneu_event_kind_name names each) */
} pneu_event_kind;

/** One located event. */
typedef struct pneu_event {
  double t;             /**< [s] time located by the root finder */
  pneu_event_kind kind; /**< what happened */
  int phase;            /**< command events: the command issued (pneu_phase); others: the
                             controller phase after the event */
  double x;             /**< [m] carriage position at the event */
  double v;             /**< [m/s] carriage speed at the event */
  char what[64];        /**< short description, e.g. "B: drain throttled at x >= x_slow" */
} pneu_event;

/** A recorded run: rows of pneu_trace_ncols doubles plus the event list. Caller-owned. The
 * standard columns come first (PNEU_COL_*); cols, if set, describes every column. */
typedef struct pneu_trace {
  size_t rows;        /**< number of rows */
  size_t cap;         /**< allocated rows */
  double *data;       /**< rows × pneu_trace_ncols, row-major */
  size_t nevents;     /**< number of events */
  size_t evcap;       /**< allocated events */
  pneu_event *events; /**< the events in time order */
  int ncols;          /**< columns of a row; 0: the standard PNEU_COL_COUNT */
  pneu_column_info *cols; /**< the ncols columns (owned; NULL: the standard ones) */
} pneu_trace;

/** Number of columns of each row. */
static inline int pneu_trace_ncols(const pneu_trace *tr) {
  return tr->ncols > 0 ? tr->ncols : (int)PNEU_COL_COUNT;
}

/**
 * Give the trace its columns (copied): the first PNEU_COL_COUNT must be the standard ones (by
 * name), at most PNEU_COL_MAX. Rows already held are dropped if the width changes. PNEU_EINVAL
 * if the table is not valid, PNEU_ENOMEM.
 */
PNEU_API pneu_status pneu_trace_set_columns(pneu_trace *tr, const pneu_column_info *cols, int n);

/** Column c of the trace (the standard table if it has none); NULL if out of range. */
PNEU_API const pneu_column_info *pneu_trace_column(const pneu_trace *tr, int c);

/** Index of a column name in the trace, -1 if it has none. */
PNEU_API int pneu_trace_column_find(const pneu_trace *tr, const char *name);

PNEU_API void pneu_trace_init(pneu_trace *tr);
PNEU_API void pneu_trace_clear(pneu_trace *tr); /**< forget rows and events, keep memory */
PNEU_API void pneu_trace_free(pneu_trace *tr);
/** Append one row (pneu_trace_ncols values). */
PNEU_API pneu_status pneu_trace_push(pneu_trace *tr, const double *row);
/** Append one event. */
PNEU_API pneu_status pneu_trace_push_event(pneu_trace *tr, const pneu_event *ev);
/** Pointer to row i. */
static inline const double *pneu_trace_row(const pneu_trace *tr, size_t i) {
  return tr->data + i * (size_t)pneu_trace_ncols(tr);
}

/* A trace column as a function of time, piecewise linear between rows (the five-stage report,
 * the fit's resampling of the model at measured instants, the bench's comparison of two traces
 * on a common grid). Rows must be in non-decreasing time; an event adds a row at the event
 * time, so a time may repeat: the later of such rows is used. */

/** Index of the last row with time <= t (0 if t precedes every row, or there are no rows). */
PNEU_API size_t pneu_trace_row_at(const pneu_trace *tr, double t);

/** Column col at time t: linear between rows, constant beyond the ends; NaN without rows. */
PNEU_API double pneu_trace_value_at(const pneu_trace *tr, int col, double t);

/**
 * Statistics of column col over [t0, t1], the ends interpolated (pneu_trace_value_at): *mean
 * the exact trapezoidal mean of the piecewise linear column (the value at t0 if t1 <= t0),
 * *min and *max over the two end values and the rows inside. min and max may be NULL. The trace
 * must have rows.
 */
PNEU_API void pneu_trace_window(const pneu_trace *tr, int col, double t0, double t1, double *mean,
                                double *min, double *max);

#ifdef __cplusplus
}
#endif
#endif
