/*
 * Figures drawn with PLplot's cairo devices (pngcairo, svgcairo, pdfcairo), see
 * include/pneudrive/output.h: the cycle like the article's Fig. 6 (pneu_plot_write), its
 * overlay, the article's Fig. 1 (pneu_plot_phase) and a document of text pages; and the drawing
 * kit (src/io/plot_kit.h) with which the fitting layer draws the charts of its studies
 * (src/fit/study_plot.c: a sweep's design chart, a robustness study's histograms, the cycle
 * time against the valves' delay), so that this layer knows none of the fitting layer's types.
 *
 * Fig. 6 layout: panels stacked on one time axis, (a) position and speed, (b) pressures
 * P1-P5, (c) temperatures T1, T2, (d) spool displacements and braking force, each drawing the
 * trace's columns of its kind (pneu_column_info.panel, which follows the netlist: a chamber
 * beyond the reference ones adds its pressure to (b)); panels with two
 * quantities use a left and a right axis. The stages of the five-stage report are dashed
 * vertical lines named on every panel; each panel has a legend to its right.
 * Every column of a panel's kind is drawn. A pneumatic line's cells (columns "pL_1_Pa" ..
 * "pL_N_Pa", docs/lines.md) are one family of thin curves under the chambers' curves, in a
 * sequential colour map of the family's own (cell 1, the near end, dark; cell N, the far end,
 * light), with two legend rows, "L.1 near end" and "L.N far end", in the end cells' colours. A
 * legend lists at most PNEU_PLOT_LEGEND_ROWS rows (src/io/plot.h); past that its last row says
 * how many curves it does not list ("+ 17 not listed"): all are drawn.
 *
 * Every figure, the studies' charts too, goes through plot_render(), which owns everything
 * about files and PLplot's state; the figures only draw.
 *
 * Files: PLplot writes the file itself, by name. It is given a temporary file next to the
 * target (plsfnam) and the finished file is renamed over the target (src/io/outfile.h).
 *
 * PLplot's error paths print and exit: plexit() calls the user exit handler, then prints and
 * calls exit(). The library must never exit, so the handler records the message and longjmp()s
 * back here (PLplot's documented way out is a handler that does not return); plabort()
 * messages (non-fatal) are recorded through the abort handler and turned into a failure.
 * Errors are avoided up front: the device is looked up with plgDevs (an unknown device would
 * make plinit ask on stdin), the file is created before PLplot opens it, data are checked
 * finite. PLplot keeps global state: this is not thread-safe. A private stream (plmkstrm) is
 * used so that a caller's own PLplot stream is left alone.
 *
 * PLplot's own output stays to itself: its abort messages go to a buffer (plsError), and its
 * warnings (plwarn prints them unconditionally) and anything a driver prints go to a scratch
 * file while plot_render runs (the process's stdout and stderr are redirected around the
 * PLplot calls and restored); the first line of that text names a failure PLplot did not
 * report otherwise. Text handed to PLplot (the title) is made valid UTF-8 first: control
 * characters and bytes that are not UTF-8 shown as \xNN (pneu_text_escape), "#" (PLplot's
 * escape character) doubled.
 */
#define _POSIX_C_SOURCE 200809L

#include <ctype.h>
#include <math.h>
#include <plplot.h>
#include <setjmp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "io/outfile.h"
#include "io/plot.h"
#include "io/plot_kit.h"
#include "io/plot_labels.h"
#include "pneudrive/graph.h"
#include "pneudrive/io.h"
#include "pneudrive/output.h"

/* ---- PLplot error hooks ------------------------------------------------------------------ */

static jmp_buf plot_escape;
static int plot_armed;
static char plot_message[256];

static void keep_message(const char *m) {
  if (plot_message[0] || !m) return;
  snprintf(plot_message, sizeof plot_message, "%s", m);
  for (char *c = plot_message; *c; ++c)
    if ((unsigned char)*c < 0x20) *c = ' ';
}

static int plot_on_exit(PLCHAR_VECTOR message) {
  keep_message(message && *message ? message : "PLplot fatal error");
  if (plot_armed) {
    plot_armed = 0;
    longjmp(plot_escape, 1);
  }
  return 1; /* not inside plot_render: let PLplot exit as it would anyway */
}

static void plot_on_abort(PLCHAR_VECTOR message) { keep_message(message); }

/* While PLplot runs: its stdout and stderr into a scratch file (PLplot's text is never shown). */
typedef struct plot_quiet {
  FILE *scratch;
  int saved[2]; /* dup()s of fds 1 and 2, -1 if not redirected */
} plot_quiet;

static void quiet_begin(plot_quiet *q) {
  q->saved[0] = q->saved[1] = -1;
  q->scratch = tmpfile();
  if (!q->scratch) q->scratch = fopen("/dev/null", "w+");
  if (!q->scratch) return;
  fflush(stdout);
  fflush(stderr);
  for (int k = 0; k < 2; ++k) {
    q->saved[k] = dup(k + 1);
    if (q->saved[k] >= 0 && dup2(fileno(q->scratch), k + 1) < 0) {
      close(q->saved[k]);
      q->saved[k] = -1;
    }
  }
}

/* Restore stdout and stderr; the first line of what PLplot printed that says something (not
 * PLplot's "*** ... ***" banners) into line ("" if none). */
static void quiet_end(plot_quiet *q, char *line, size_t size) {
  line[0] = '\0';
  if (!q->scratch) return;
  fflush(stdout);
  fflush(stderr);
  for (int k = 0; k < 2; ++k) {
    if (q->saved[k] < 0) continue;
    dup2(q->saved[k], k + 1);
    close(q->saved[k]);
  }
  char buf[512];
  rewind(q->scratch);
  while (fgets(buf, sizeof buf, q->scratch)) {
    size_t n = strcspn(buf, "\r\n");
    buf[n] = '\0';
    if (n == 0 || strncmp(buf, "***", 3) == 0) continue;
    pneu_text_escape(buf, n, line, size);
    break;
  }
  fclose(q->scratch);
  q->scratch = NULL;
}

/* Text for PLplot: valid UTF-8 without control characters, PLplot's escape "#" doubled. */
static void plot_text(const char *in, char *out, size_t size) {
  char clean[512];
  pneu_text_escape(in, strlen(in), clean, sizeof clean);
  size_t o = 0;
  for (const char *c = clean; *c && o + 2 < size; ++c) {
    if (*c == '#') out[o++] = '#';
    out[o++] = *c;
  }
  out[o] = '\0';
}

/* ---- formats ------------------------------------------------------------------------------ */

/* SVG: PLplot's own svg device, which writes text as <text> (editable in an SVG editor); the
 * cairo one writes glyph outlines. */
static const char *const devices[] = {"pngcairo", "svg", "pdfcairo"};

pneu_plot_format pneu_plot_format_of(const char *path) {
  if (!path) return PNEU_PLOT_NONE;
  const char *slash = strrchr(path, '/'), *dot = strrchr(path, '.');
  if (!dot || (slash && dot < slash) || dot == path || (slash && dot == slash + 1))
    return PNEU_PLOT_NONE;
  char ext[8] = {0};
  size_t n = strlen(dot + 1);
  if (n >= sizeof ext) return PNEU_PLOT_NONE;
  for (size_t i = 0; i < n && i + 1 < sizeof ext; ++i)
    ext[i] = (char)tolower((unsigned char)dot[1 + i]);
  if (strcmp(ext, "png") == 0) return PNEU_PLOT_PNG;
  if (strcmp(ext, "svg") == 0) return PNEU_PLOT_SVG;
  if (strcmp(ext, "pdf") == 0) return PNEU_PLOT_PDF;
  return PNEU_PLOT_NONE;
}

void pneu_plot_default_options(pneu_plot_options *opt) {
  if (!opt) return;
  memset(opt, 0, sizeof *opt);
}

static int device_available(const char *name) {
  const char *menu[128] = {0}, *dev[128] = {0};
  const char **pm = menu, **pd = dev;
  int n = 128;
  plgDevs(&pm, &pd, &n);
  for (int i = 0; i < n && i < 128; ++i)
    if (dev[i] && strcmp(dev[i], name) == 0) return 1;
  return 0;
}

/* ---- drawing ------------------------------------------------------------------------------ */


static const int palette[][3] = {
    {255, 255, 255}, {0, 0, 0},      {222, 222, 222}, {90, 90, 90}, /* bg fg grid stage */
    {31, 119, 180},  {214, 39, 40},  {44, 160, 44},   {255, 127, 14},  /* curves */
    {148, 103, 189}, {140, 86, 75},  {23, 190, 207},  {188, 189, 34},
    {128, 128, 128}, {190, 190, 190}, /* failed, not at rest: neutral greys */
    {250, 222, 222}, {236, 236, 236}, /* accuracy band, column of a point not at rest */
    {255, 20, 147},                   /* shortest cycle */
};
#define NCOLORS ((int)(sizeof palette / sizeof palette[0]))

typedef struct curve {
  int col;           /* trace column */
  double scale;      /* plotted value = scale * column + offset */
  double offset;
  const char *label; /* legend text */
  int color;         /* cmap0 index */
  int style;         /* line style 1 solid, 2.. dashed */
  int right;         /* 1: right axis */
  int family;        /* the line (family of cells) the curve is a cell of; -1: none */
} curve;

/* Most curves a panel draws: every column of the trace, so none is ever left out. */
#define MAX_CURVES PNEU_COL_MAX

/* One row of a panel's legend: a curve, a line's near or far end, or a note (no line). */
typedef struct legend_row {
  char text[PNEU_PLOT_LEGEND_TEXT];
  int opt;      /* PL_LEGEND_LINE, or PL_LEGEND_NONE for a note */
  int color;    /* cmap0 index */
  int style;
  double width; /* times the data line width */
  int curves;   /* the curves the row stands for (a family's first row: all its cells) */
} legend_row;

typedef struct panel {
  char tag[8];                    /* "(a)" */
  const char *left, *right;       /* left and right axis labels (right may be NULL) */
  int kind;                       /* pneu_panel */
  curve c[MAX_CURVES];
  int shown[MAX_CURVES];          /* 1: the curve has data */
  int n, nfamilies;
  legend_row row[PNEU_PLOT_LEGEND_ROWS];
  int nrows;
} panel;

/* Fig. 6's panels in their order, with their axes; which curves each draws follows from the
 * trace's columns (pneu_column_info.panel: the netlist's), so a new chamber is drawn too. */
static const struct {
  int panel;
  const char *left, *right;
} panel_kinds[] = {
    {PNEU_PANEL_MOTION, "position x [mm]", "speed v [m/s]"},
    {PNEU_PANEL_PRESSURE, "pressure [bar, absolute]", NULL},
    {PNEU_PANEL_TEMPERATURE, "temperature [K]", NULL},
    {PNEU_PANEL_SPOOL, "spool displacement [mm]", "braking force [N]"},
};
#define NKINDS ((int)(sizeof panel_kinds / sizeof panel_kinds[0]))
#define NCURVE_COLORS (C_FAILED - C_CURVE) /* the curve colours of the palette */

/* A line's cells are drawn thinner than the chambers, under them. */
#define CELL_WIDTH 0.5

/* ---- the commands A-E of a trajectory (Fig. 6 and Fig. 1) ---------------------------- */

typedef struct phase_mark {
  double x, v, t; /* [m], [m/s], [s] */
  char letter[12]; /* "A", "B", "F", "F2", ... */
} phase_mark;

#define PHASE_MAX_MARKS 12

/* The first row at or after t (rows are in time order). */
static size_t row_at_or_after(const pneu_trace *tr, double t) {
  for (size_t i = 0; i < tr->rows; ++i)
    if (pneu_trace_row(tr, i)[PNEU_COL_TIME] >= t) return i;
  return tr->rows ? tr->rows - 1 : 0;
}

/* A trajectory's marks from its events: A (start), each command by the letter its event names
 * ("B: slow down", "F: switch", "D: brake commanded", a profile's switches as F1, F2, ...),
 * E where it comes to rest. Events read back from a CSV name the stage-2 command B; it is the
 * switch F of a bang-bang command when chamber 2 is then fed from the supply (G2, the flow out
 * of chamber 2 to the reservoirs, below zero: counter-pressure braking), which a trapezoid's
 * throttled drain never does. */
static int phase_marks(const pneu_trace *tr, phase_mark *mk) {
  int n = 0, nprof = 0;
  for (size_t i = 0; i < tr->nevents && n < PHASE_MAX_MARKS; ++i) {
    const pneu_event *e = &tr->events[i];
    char letter[12] = "";
    if (e->kind == PNEU_EVENT_STOPPED) {
      strcpy(letter, "E");
    } else if (e->kind == PNEU_EVENT_COMMAND) {
      if (strncmp(e->what, "profile:", 8) == 0) {
        if (e->t <= 0) continue; /* the profile's first point is the start A */
        snprintf(letter, sizeof letter, "F%d", ++nprof % 100);
      } else if (e->what[0] >= 'A' && e->what[0] <= 'Z' && e->what[1] == ':') {
        letter[0] = e->what[0];
        letter[1] = '\0';
      }
      if (letter[0] == 'B' && strstr(e->what, "(from the stage column)")) {
        double g2 = INFINITY;
        for (size_t r = row_at_or_after(tr, e->t); r < tr->rows; ++r) {
          const double *row = pneu_trace_row(tr, r);
          if (row[PNEU_COL_STAGE] != PNEU_PHASE_SLOW) break;
          if (isfinite(row[PNEU_COL_G2])) g2 = fmin(g2, row[PNEU_COL_G2]);
        }
        if (g2 < 0) letter[0] = 'F';
      }
    }
    if (!letter[0]) continue;
    if (n > 0 && strcmp(mk[n - 1].letter, letter) == 0) continue; /* a command repeated */
    if (n > 0 && e->t - mk[n - 1].t < 1e-3 && strlen(mk[n - 1].letter) + strlen(letter) + 2 <
                                                  sizeof mk[n - 1].letter) {
      /* two commands within 1 ms share one mark: "F2/D" */
      strcat(mk[n - 1].letter, "/");
      strcat(mk[n - 1].letter, letter);
      continue;
    }
    mk[n] = (phase_mark){.x = e->x, .v = e->v, .t = e->t};
    snprintf(mk[n].letter, sizeof mk[n].letter, "%s", letter);
    ++n;
  }
  return n;
}

typedef struct figure {
  const pneu_trace *tr;
  const pneu_report *rep;
  const char *title;
  double t0, t1;     /* time axis */
  double *xs, *ys;   /* scratch of tr->rows points */
  double chr;        /* character scale */
  double line_width; /* data line width */
  panel panels[NKINDS]; /* the panels that have curves, in order */
  int npanels;
  unsigned char cell_rgb[PNEU_COL_MAX][3]; /* colours of the lines' cells: cmap0 NCOLORS + i */
  int ncells;
  int *drawn; /* if not NULL: the curves each panel drew, counted as they are drawn */
  /* --with: further traces drawn over the first in the same panels, dashed */
  const pneu_trace *with[PNEU_PLOT_MAX_TRAJECTORIES - 1];
  int nwith;
  char with_note[600]; /* "solid: a.csv   dashed: b.csv" */
  phase_mark mark[PHASE_MAX_MARKS]; /* the commands A-E of the first trace */
  int nmark;
  int zoom;      /* 1: a zoom view of the end of the motion beside each panel */
  double z0, z1; /* its time window */
  /* the pressure and temperature axes in the unit set (pneu_plot_options.units): their titles
   * and what a plotted value (the column's plot scale times SI) gets added: -p_atm in bar for
   * gauge pressures, -273.15 for degC */
  char p_axis[64], t_axis[64];
  double p_offset, t_offset;
} figure;

/* The offset of a curve of panel kind `kind` whose values are plotted as scale × SI. */
static double axis_offset(const figure *fg, int kind, double scale) {
  return kind == PNEU_PANEL_PRESSURE ? fg->p_offset * scale
         : kind == PNEU_PANEL_TEMPERATURE ? fg->t_offset : 0.0;
}

/* A line's cell: the engine names cell k (1..N) of line L "L.k", so its pressure column is
 * "pL_k_Pa" (temperature "TL_k_K"; '.' is '_' in a column name, and so in a CSV read back).
 * Returns k and the length of the name's part before "_k" (the letter and L) in *stem; 0 if
 * the name is not of that form. */
static int cell_index(const char *name, size_t *stem) {
  const size_t n = strlen(name);
  size_t unit = 0;
  if (name[0] == 'p' && n > 3 && strcmp(name + n - 3, "_Pa") == 0) unit = 3;
  if (name[0] == 'T' && n > 2 && strcmp(name + n - 2, "_K") == 0) unit = 2;
  if (!unit) return 0;
  const size_t e = n - unit;
  size_t b = e;
  while (b > 0 && isdigit((unsigned char)name[b - 1])) --b;
  if (b == e || e - b > 3 || b < 3 || name[b - 1] != '_' || name[b] == '0') return 0;
  *stem = b - 1;
  int k = 0;
  for (size_t i = b; i < e; ++i) k = 10 * k + (name[i] - '0');
  return k;
}

/* The number of cells of the line whose cell 1 is column c: columns c, c+1, ... named cells
 * 1, 2, ... of one line, on panel kind `kind`'s left axis; 0 if c is not a cell 1 or the line
 * has one cell (drawn as a chamber). */
static int family_at(const pneu_trace *tr, int c, int kind) {
  const int nc = pneu_trace_ncols(tr);
  const char *first = pneu_trace_column(tr, c)->name;
  size_t stem = 0, s = 0;
  if (c < PNEU_COL_COUNT || cell_index(first, &stem) != 1) return 0;
  int n = 0;
  while (c + n < nc) {
    const pneu_column_info *in = pneu_trace_column(tr, c + n);
    if (in->panel != kind || in->right || cell_index(in->name, &s) != n + 1 || s != stem ||
        memcmp(in->name, first, stem) != 0)
      break;
    ++n;
  }
  return n > 1 ? n : 0;
}

/* The sequential colour maps of a panel's lines (the first line's, the second's, ...): cell 1
 * (the near end) dark, the far end light; three anchors each, RGB between them linear. */
static const unsigned char cell_maps[][3][3] = {
    {{68, 1, 84}, {38, 130, 142}, {110, 206, 88}}, /* viridis, 0 to 0.8 */
    {{127, 39, 4}, {217, 72, 1}, {253, 141, 60}},   /* oranges */
    {{8, 48, 107}, {33, 113, 181}, {107, 174, 214}}, /* blues */
    {{20, 20, 20}, {100, 100, 100}, {160, 160, 160}}, /* greys */
};
#define NCELL_MAPS ((int)(sizeof cell_maps / sizeof cell_maps[0]))

static void cell_color(int map, double t, unsigned char *rgb) {
  const unsigned char(*a)[3] = cell_maps[map % NCELL_MAPS];
  const int seg = t < 0.5 ? 0 : 1;
  const double u = t < 0.5 ? 2.0 * t : 2.0 * t - 1.0;
  for (int i = 0; i < 3; ++i)
    rgb[i] = (unsigned char)lround(a[seg][i] + u * (a[seg + 1][i] - a[seg][i]));
}

/* A legend row with a line (or a note: opt PL_LEGEND_NONE); the caller writes its text. */
static legend_row *legend_row_add(legend_row *rows, int *n, int opt, int color, int style,
                                  double width, int curves) {
  legend_row *r = &rows[(*n)++];
  r->text[0] = '\0';
  r->opt = opt;
  r->color = color;
  r->style = style;
  r->width = width;
  r->curves = curves;
  return r;
}

/* The legend of a panel: one row per curve with data, two per line (its near end, cell 1, and
 * its far end, cell N, in their colours: the cells between are drawn in the colours between).
 * If the rows do not fit, the last row says how many curves are drawn but not listed. */
static void panel_legend(panel *p) {
  legend_row all[MAX_CURVES]; /* a row per curve at most: a line has two rows, 2 cells or more */
  int n = 0;
  for (int k = 0; k < p->n; ++k) {
    const curve *c = &p->c[k];
    if (c->family < 0) {
      if (p->shown[k]) {
        char *t = legend_row_add(all, &n, PL_LEGEND_LINE, c->color, c->style, 1.0, 1)->text;
        snprintf(t, PNEU_PLOT_LEGEND_TEXT, "%s", c->label);
        const size_t len = strlen(t);
        if (!p->right && len > 8 && strcmp(t + len - 8, " (right)") == 0) t[len - 8] = '\0';
      }
      continue;
    }
    int last = k, any = 0;
    while (last + 1 < p->n && p->c[last + 1].family == c->family) ++last;
    for (int i = k; i <= last; ++i) any |= p->shown[i];
    if (any) {
      const char *far = strchr(p->c[last].label, ' '); /* "P drain.16": "drain.16" */
      far = far ? far + 1 : p->c[last].label;
      const char *near = strchr(c->label, ' ');
      near = near ? near + 1 : c->label;
      snprintf(legend_row_add(all, &n, PL_LEGEND_LINE, c->color, 1, 1.0, last - k + 1)->text,
               PNEU_PLOT_LEGEND_TEXT, "%.40s near end", near);
      snprintf(legend_row_add(all, &n, PL_LEGEND_LINE, p->c[last].color, 1, 1.0, 0)->text,
               PNEU_PLOT_LEGEND_TEXT, "%.40s far end", far);
    }
    k = last;
  }
  int keep = n <= PNEU_PLOT_LEGEND_ROWS ? n : PNEU_PLOT_LEGEND_ROWS - 1;
  if (keep < n && all[keep].curves == 0) --keep; /* a line's two rows stay together */
  int more = 0;
  for (int i = keep; i < n; ++i) more += all[i].curves;
  p->nrows = keep;
  memcpy(p->row, all, (size_t)keep * sizeof *all);
  if (keep < n)
    snprintf(legend_row_add(p->row, &p->nrows, PL_LEGEND_NONE, C_FG, 1, 1.0, 0)->text,
             PNEU_PLOT_LEGEND_TEXT, "+ %d not listed", more);
}

static int column_has_data(const pneu_trace *tr, int c);

/* 1 if column c is zero in every row (a spool of a program-level trace, which has none). */
static int column_all_zero(const pneu_trace *tr, int c) {
  for (size_t i = 0; i < tr->rows; ++i)
    if (pneu_trace_row(tr, i)[c] != 0.0) return 0;
  return 1;
}

/* Panel (d) at the program level: its spools are zero throughout (the program level has none),
 * so they are not drawn, and the braking force takes the left axis alone. */
static void spool_panel_program_level(const pneu_trace *tr, panel *p) {
  int left = 0;
  for (int k = 0; k < p->n; ++k)
    if (!p->c[k].right && p->shown[k]) {
      if (column_all_zero(tr, p->c[k].col))
        p->shown[k] = 0;
      else
        left = 1;
    }
  if (left || !p->right) return;
  p->left = p->right;
  p->right = NULL;
  for (int k = 0; k < p->n; ++k) p->c[k].right = 0;
}

/* The panels of a trace: each kind with at least one column, its curves in column order (left
 * axis, then right axis); every column of the kind is a curve. A column's colour is its own
 * (the standard columns') or the next the panel has not used (after the eighth: the colours
 * again, dashed); a line's cells (family_at) are a family of curves in a sequential colour map
 * of their own, cell 1 to cell N. */
static void figure_panels(figure *fg) {
  fg->npanels = 0;
  fg->ncells = 0;
  for (int k = 0; k < NKINDS; ++k) {
    panel *p = &fg->panels[fg->npanels];
    memset(p, 0, sizeof *p);
    p->left = panel_kinds[k].panel == PNEU_PANEL_PRESSURE      ? fg->p_axis
              : panel_kinds[k].panel == PNEU_PANEL_TEMPERATURE ? fg->t_axis
                                                                : panel_kinds[k].left;
    p->right = panel_kinds[k].right;
    p->kind = panel_kinds[k].panel;
    int used = 0; /* bit i: curve colour i taken */
    const int nc = pneu_trace_ncols(fg->tr);
    for (int j = 0; j < 2 * nc && p->n < MAX_CURVES; ++j) { /* the left axis's curves first */
      const int c = j % nc;
      const pneu_column_info *in = pneu_trace_column(fg->tr, c);
      if (in->panel != panel_kinds[k].panel || in->right != (j >= nc)) continue;
      if (in->right && !p->right) continue; /* no right axis on this panel */
      const int cells = in->right ? 0 : family_at(fg->tr, c, p->kind);
      if (cells > 0) { /* a line: its cells, cell 1 dark to cell N light */
        for (int i = 0; i < cells && p->n < MAX_CURVES && fg->ncells < PNEU_COL_MAX; ++i) {
          const pneu_column_info *ci = pneu_trace_column(fg->tr, c + i);
          cell_color(p->nfamilies, (double)i / (cells - 1), fg->cell_rgb[fg->ncells]);
          p->c[p->n++] = (curve){c + i, ci->scale, axis_offset(fg, p->kind, ci->scale),
                                 ci->label[0] ? ci->label : ci->name, NCOLORS + fg->ncells++, 1,
                                 0, p->nfamilies};
        }
        ++p->nfamilies;
        j += cells - 1;
        continue;
      }
      int color = in->color, style = 1;
      if (color < 0 || color >= NCURVE_COLORS) {
        color = 0;
        while (color < NCURVE_COLORS && (used >> color & 1)) ++color;
        if (color == NCURVE_COLORS) {
          color = p->n % NCURVE_COLORS;
          style = 2 + (p->n / NCURVE_COLORS) % 7;
        }
      }
      used |= 1 << color;
      p->c[p->n++] = (curve){c, in->scale, in->right ? 0 : axis_offset(fg, p->kind, in->scale),
                             in->label[0] ? in->label : in->name, C_CURVE + color, style,
                             in->right, -1};
    }
    if (p->n == 0) continue;
    for (int i = 0; i < p->n; ++i) p->shown[i] = column_has_data(fg->tr, p->c[i].col);
    if (p->kind == PNEU_PANEL_SPOOL) spool_panel_program_level(fg->tr, p);
    panel_legend(p);
    snprintf(p->tag, sizeof p->tag, "(%c)", 'a' + fg->npanels);
    ++fg->npanels;
  }
}

/* The layout of fg's panels into out (drawn: the curves each drew, or NULL). */
static void layout_of(const figure *fg, const int *drawn, pneu_plot_layout *out) {
  memset(out, 0, sizeof *out);
  out->npanels = fg->npanels;
  for (int i = 0; i < fg->npanels && i < PNEU_PLOT_PANELS; ++i) {
    const panel *p = &fg->panels[i];
    pneu_plot_panel_layout *o = &out->panel[i];
    o->kind = p->kind;
    o->ncurves = p->n;
    o->drawn = drawn ? drawn[i] : 0;
    o->nfamilies = p->nfamilies;
    for (int k = 0; k < p->n; ++k) {
      o->col[k] = p->c[k].col;
      o->family[k] = p->c[k].family;
    }
    o->nlegend = p->nrows;
    for (int r = 0; r < p->nrows; ++r) memcpy(o->legend[r], p->row[r].text, sizeof o->legend[r]);
    snprintf(o->axis, sizeof o->axis, "%s", p->left ? p->left : "");
    o->lo = INFINITY, o->hi = -INFINITY;
    for (int k = 0; k < p->n; ++k)
      for (size_t r = 0; !p->c[k].right && r < fg->tr->rows; ++r) {
        const double v = p->c[k].scale * pneu_trace_row(fg->tr, r)[p->c[k].col] + p->c[k].offset;
        if (isfinite(v)) o->lo = fmin(o->lo, v), o->hi = fmax(o->hi, v);
      }
  }
}

static int column_has_data(const pneu_trace *tr, int c) {
  for (size_t i = 0; i < tr->rows; ++i)
    if (isfinite(pneu_trace_row(tr, i)[c])) return 1;
  return 0;
}

/* An axis range [lo, hi] around the data range [a, b], widened by `margin` of the span each
 * side, or by 10 % of the value if the data are flat; 0 (lo, hi untouched) if there are no data
 * (a > b, e.g. INFINITY, -INFINITY). */
int plot_pad_range(double a, double b, double margin, double *lo, double *hi) {
  if (!(a <= b)) return 0;
  double span = b - a, mag = fmax(fabs(a), fabs(b));
  if (span <= 1e-9 * fmax(mag, 1e-300)) { /* flat: a band around the value */
    double h = mag > 0 ? 0.1 * mag : 1.0;
    a -= h;
    b += h;
  } else {
    a -= margin * span;
    b += margin * span;
  }
  *lo = a;
  *hi = b;
  return 1;
}

/* The column of --with trace w that has the name of column col of the first trace; -1: none. */
static int with_column(const figure *fg, int w, int col) {
  return pneu_trace_column_find(fg->with[w], pneu_trace_column(fg->tr, col)->name);
}

/* Range of the panel's curves (those drawn) on one side, over every trace; 0 if none has
 * data. */
static int side_range(const figure *fg, const panel *p, int right, double *lo, double *hi) {
  double a = INFINITY, b = -INFINITY;
  for (int k = 0; k < p->n; ++k) {
    if (p->c[k].right != right || !p->shown[k]) continue;
    for (int w = -1; w < fg->nwith; ++w) {
      const pneu_trace *tr = w < 0 ? fg->tr : fg->with[w];
      const int col = w < 0 ? p->c[k].col : with_column(fg, w, p->c[k].col);
      if (col < 0) continue;
      for (size_t i = 0; i < tr->rows; ++i) {
        double v = p->c[k].scale * pneu_trace_row(tr, i)[col] + p->c[k].offset;
        if (!isfinite(v)) continue;
        if (v < a) a = v;
        if (v > b) b = v;
      }
    }
  }
  return plot_pad_range(a, b, 0.05, lo, hi);
}

/* Column cy (scaled by sy, offset by oy) of tr against column cx (scaled by sx) in the current color, in line
 * style and width, skipping non-finite points: each finite run is one polyline; xs, ys hold
 * tr->rows points. The figures of a trace and of the phase plane draw their curves with it. */
static void trace_line(const pneu_trace *tr, int cx, double sx, int cy, double sy, double oy,
                       int style, double width, PLFLT *xs, PLFLT *ys) {
  size_t n = 0;
  pllsty(style);
  plwidth(width);
  for (size_t i = 0; i <= tr->rows; ++i) {
    const double *row = i < tr->rows ? pneu_trace_row(tr, i) : NULL;
    const double a = row ? sx * row[cx] : NAN, b = row ? sy * row[cy] + oy : NAN;
    if (isfinite(a) && isfinite(b)) {
      xs[n] = a;
      ys[n] = b;
      ++n;
      continue;
    }
    if (n > 1) plline((PLINT)n, xs, ys);
    n = 0;
  }
  pllsty(1);
  plwidth(1.0);
}

/* Draw one curve against time, width times the figure's line width. */
static void draw_curve(const figure *fg, const curve *c, double width) {
  plcol0(c->color);
  trace_line(fg->tr, PNEU_COL_TIME, 1.0, c->col, c->scale, c->offset, c->style,
             width * fg->line_width,
             fg->xs, fg->ys);
}

/* The time of the stop line: the end of the last stage if the carriage came to rest; NAN if it
 * did not. */
static double stop_time(const figure *fg) {
  double last_end = NAN;
  for (int s = 0; s < PNEU_STAGE_COUNT; ++s)
    if (fg->rep->stage[s].present) last_end = fg->rep->stage[s].t_end;
  return fg->rep->stopped ? last_end : NAN;
}

/* The stages' boundaries (each stage's start and the stop) as dashed lines over the current
 * window [t0, t1] x [lo, hi]. Their names and the commands' letters are in the strip above the
 * top panel (stage_strip). */
static void draw_stage_lines(const figure *fg, double t0, double t1, double lo, double hi) {
  if (!fg->rep) return;
  plcol0(C_STAGE);
  pllsty(2);
  for (int s = 0; s < PNEU_STAGE_COUNT; ++s) {
    const pneu_stage_report *st = &fg->rep->stage[s];
    if (st->present && st->t_start > t0 && st->t_start < t1)
      pljoin(st->t_start, lo, st->t_start, hi);
  }
  const double te = stop_time(fg);
  if (isfinite(te) && te > t0 && te < t1) pljoin(te, lo, te, hi);
  pllsty(1);
}

/* ---- the stage strip: the commands A-E and the stages' names above the top panel ------------ */

#define STRIP_ROWS 4    /* row 0: the commands' letters; rows 1-3: the stages' names */
#define STRIP_ITEMS (PHASE_MAX_MARKS + PNEU_STAGE_COUNT)
#define STRIP_SCALE 0.8 /* of the figure's character height */

typedef struct strip_item {
  const char *text;
  double x, w; /* centre and width [page fractions] */
  int row;
} strip_item;

typedef struct stage_strip {
  double vx0, vx1, t0, t1; /* the view: page x of times t0 and t1 */
  strip_item item[STRIP_ITEMS];
  int n, rows;
} stage_strip;

static double strip_x(const stage_strip *s, double t) {
  return s->vx0 + (t - s->t0) / (s->t1 - s->t0) * (s->vx1 - s->vx0);
}

/* The item of row `row` that an item of width w centred at x would come within `gap` of; -1
 * if none. */
static int strip_hit(const stage_strip *s, int row, double x, double w, double gap) {
  for (int i = 0; i < s->n; ++i)
    if (s->item[i].row == row && fabs(s->item[i].x - x) < 0.5 * (s->item[i].w + w) + gap)
      return i;
  return -1;
}

/* Put an item of width w centred at x in the first row from `first` where it keeps `gap` to
 * the items there, moved right past those in its way as long as its centre stays below xmax
 * (the last row if no row has room). */
static void strip_put(stage_strip *s, const char *text, double x, double w, int first,
                      double gap, double xmax) {
  if (s->n >= STRIP_ITEMS) return;
  int row = first;
  double at = x;
  for (; row < STRIP_ROWS - 1; ++row) {
    at = x;
    int hit;
    while ((hit = strip_hit(s, row, at, w, gap)) >= 0 && at <= xmax)
      at = s->item[hit].x + 0.5 * (s->item[hit].w + w) + gap + 1e-9;
    if (hit < 0 && at <= xmax) break;
  }
  if (row == STRIP_ROWS - 1) at = x;
  s->item[s->n++] = (strip_item){text, at, w, row};
  if (row + 1 > s->rows) s->rows = row + 1;
}

/* The strip of the view [vx0, vx1] (page) showing times [t0, t1]: the letters of the commands
 * at lo <= t < hi and the names of stages s0 .. s1 - 1 are placed, a name centred over its
 * stage (within the view), a letter at its time. Needs PLplot initialised. */
static void strip_place(const figure *fg, stage_strip *s, double vx0, double vx1, double t0,
                        double t1, double lo, double hi, int s0, int s1) {
  memset(s, 0, sizeof *s);
  s->vx0 = vx0, s->vx1 = vx1, s->t0 = t0, s->t1 = t1;
  if (!fg->rep) return;
  plschr(0.0, STRIP_SCALE * fg->chr);
  double w, h, gap;
  labels_text_size("n", &gap, &h);
  gap *= 0.5;
  for (int j = 0; j < fg->nmark; ++j) {
    const phase_mark *m = &fg->mark[j];
    if (m->t < lo || m->t >= hi) continue;
    labels_text_size(m->letter, &w, &h);
    strip_put(s, m->letter, strip_x(s, m->t), w, 0, gap, vx1 + 0.5 * w);
  }
  for (int k = s0; k < s1; ++k) {
    const pneu_stage_report *st = &fg->rep->stage[k];
    const double a = fmax(st->t_start, t0), b = fmin(st->t_end, t1);
    if (!st->present || !(b > a)) continue;
    const char *name = pneu_stage_name(k);
    labels_text_size(name, &w, &h);
    double x = strip_x(s, 0.5 * (a + b));
    x = fmin(fmax(x, vx0 + 0.5 * w), vx1 - 0.5 * w); /* over the view */
    strip_put(s, name, x, w, 1, gap, fmax(x, fmin(strip_x(s, b), vx1 - 0.5 * w)));
  }
  plschr(0.0, fg->chr);
}

/* The height of a strip row [page fraction]: a text's height and a tenth. */
static double strip_row_height(const figure *fg) {
  double w, h;
  plschr(0.0, STRIP_SCALE * fg->chr);
  labels_text_size("A", &w, &h);
  plschr(0.0, fg->chr);
  return 1.1 * h;
}

/* Draw strip s with its bottom at page height y0, rows of height rh. */
static void strip_draw(const figure *fg, const stage_strip *s, double y0, double rh, int rows) {
  if (s->n == 0 || rows == 0) return;
  /* a margin each side: a letter at the view's edge is not clipped */
  const double m = 0.03, tpp = (s->t1 - s->t0) / (s->vx1 - s->vx0);
  plvpor(s->vx0 - m, s->vx1 + m, y0, y0 + rows * rh);
  plwind(s->t0 - m * tpp, s->t1 + m * tpp, 0.0, rows);
  plschr(0.0, STRIP_SCALE * fg->chr);
  double w, h;
  labels_text_size("A", &w, &h);
  /* the reference point of a text is the middle of its capitals: the descent above the row's
   * bottom (plot_labels.c: 0.82 of the 1.37 character heights of a box) */
  const double up = (0.05 * rh + 0.82 / 1.37 * h) / rh;
  for (int i = 0; i < s->n; ++i) {
    const strip_item *it = &s->item[i];
    const double t = s->t0 + (it->x - s->vx0) / (s->vx1 - s->vx0) * (s->t1 - s->t0);
    plcol0(it->row == 0 ? C_FG : C_STAGE);
    label_text(PLOT_BOX_OUT, t, it->row + up, 1.0, 0.0, 0.5, it->text);
  }
  plschr(0.0, fg->chr);
}

/* Record the box of a legend pllegend drew: to the right outside the viewport, `off` beyond it
 * (normalised viewport units), vertically centred (inside 0), or inside it at the bottom,
 * centred, `off` above the bottom (inside 1). lh: its height as pllegend returned it (viewport
 * units); its width is estimated here from the texts (pllegend's own uses Hershey metrics,
 * narrower than the fonts drawn): plot_width of lines, text_offset character widths, the
 * longest text at text_scale of the default character height. */
static void record_legend(double lh, int inside, double off, double plot_width,
                          double text_offset, double text_scale, const char *const *text, int n,
                          double chr) {
  PLFLT vx0, vx1, vy0, vy1;
  plgvpd(&vx0, &vx1, &vy0, &vy1);
  const double vw = vx1 - vx0, vh = vy1 - vy0;
  plschr(0.0, text_scale);
  double tw = 0, th = 0;
  for (int k = 0; k < n; ++k) {
    double w, h;
    labels_text_size(text[k], &w, &h);
    tw = fmax(tw, w);
    th = h;
  }
  plschr(0.0, chr);
  const double width = plot_width * vw + text_offset * th + tw;
  if (inside) {
    const double y0 = vy0 + off * vh;
    const double xc = 0.5 * (vx0 + vx1);
    labels_add(PLOT_BOX_LEGEND, labels_current_frame(), xc - 0.5 * width - 0.5 * th, y0,
               xc + 0.5 * width + 0.5 * th, y0 + lh * vh, "legend");
  } else {
    const double x0 = vx1 + off * vw, yc = 0.5 * (vy0 + vy1);
    labels_add(PLOT_BOX_LEGEND, -1, x0, yc - 0.5 * lh * vh, x0 + width, yc + 0.5 * lh * vh,
               "legend");
  }
}

/* The legend of panel p, `off` (viewport widths) to the right of the current viewport. */
static void draw_legend(const figure *fg, const panel *p, double off) {
  PLINT opt[PNEU_PLOT_LEGEND_ROWS], text_colors[PNEU_PLOT_LEGEND_ROWS],
      line_colors[PNEU_PLOT_LEGEND_ROWS], line_styles[PNEU_PLOT_LEGEND_ROWS];
  PLFLT line_widths[PNEU_PLOT_LEGEND_ROWS];
  const char *text[PNEU_PLOT_LEGEND_ROWS];
  const int n = p->nrows;
  for (int k = 0; k < n; ++k) {
    opt[k] = p->row[k].opt;
    text_colors[k] = C_FG;
    line_colors[k] = p->row[k].color;
    line_styles[k] = p->row[k].style;
    line_widths[k] = p->row[k].width * fg->line_width;
    text[k] = p->row[k].text;
  }
  if (n == 0) return;
  PLFLT w, h;
  /* pllegend's text_scale is relative to the default character height, not the current one */
  /* no box: PLplot sizes it with Hershey metrics, narrower than the cairo fonts drawn */
  pllegend(&w, &h, 0,
           PL_POSITION_RIGHT | PL_POSITION_OUTSIDE | PL_POSITION_VIEWPORT, off, 0.0, 0.05,
           C_BG, C_FG, 1, 0, 0, n, opt, 0.8, 0.85 * fg->chr, 1.8, 0.0,
           text_colors, text, NULL, NULL, NULL, NULL, line_colors, line_styles, line_widths,
           NULL, NULL, NULL, NULL);
  record_legend(h, 0, off, 0.05, 0.8, 0.85 * fg->chr, text, n, fg->chr);
}

/* How a panel is drawn: over the whole time axis alone, over the whole axis beside a zoom
 * (the zoom's window shaded), or the zoom on the end of the motion. */
enum { VIEW_FULL = 0, VIEW_MAIN = 1, VIEW_ZOOM = 2 };

/* The page columns of the views: the panels' left edge, the right edge of the whole-axis view
 * beside a zoom, the zoom's left edge, the panels' right edge (the legends beyond it). */
#define VIEW_X0 0.08
#define VIEW_MAIN_X1 0.50
#define VIEW_ZOOM_X0 0.535
#define VIEW_X1 0.75


/* The curves of the --with traces over the current window: each curve of the first trace that
 * another has (by column name), in its colour, dashed (the second trace), long dashes (the
 * third), ... */
static void draw_with(const figure *fg, const panel *p, int right) {
  for (int w = 0; w < fg->nwith; ++w)
    for (int k = 0; k < p->n; ++k) {
      const curve *c = &p->c[k];
      if (!p->shown[k] || c->family >= 0 || c->right != right) continue;
      const int col = with_column(fg, w, c->col);
      if (col < 0) continue;
      plcol0(c->color);
      trace_line(fg->with[w], PNEU_COL_TIME, 1.0, col, c->scale, c->offset, 2 + w % 7,
                 0.8 * fg->line_width, fg->xs, fg->ys);
    }
}

static void draw_view(const figure *fg, const panel *p, int index, double vx0, double vx1,
                      double ybot, double ytop, int view) {
  const int *shown = p->shown;
  int any_left = 0, any_right = 0;
  for (int k = 0; k < p->n; ++k)
    if (shown[k]) *(p->c[k].right ? &any_right : &any_left) = 1;
  const int bottom = index == fg->npanels - 1;
  double lo = -1, hi = 1, rlo = -1, rhi = 1;
  if (any_left) side_range(fg, p, 0, &lo, &hi);
  if (any_right) side_range(fg, p, 1, &rlo, &rhi);
  const int two_axes = p->right != NULL;
  const double t0 = view == VIEW_ZOOM ? fg->z0 : fg->t0, t1 = view == VIEW_ZOOM ? fg->z1 : fg->t1;

  plvpor(vx0, vx1, ybot, ytop);
  plwind(t0, t1, lo, hi);
  labels_frame();
  if (view == VIEW_MAIN) { /* where the zoom looks */
    plcol0(C_NOREST_COL);
    plot_fill_rect(fg->z0, lo, fg->z1, hi);
  }
  plcol0(C_GRID);
  plbox("g", 0.0, 0, "g", 0.0, 0);
  plcol0(C_FG);
  /* the left scale's numbers on the whole-axis view; the right scale's on the last view */
  const char *yopt = view == VIEW_ZOOM  ? (two_axes ? "bst" : "bcst")
                     : view == VIEW_MAIN ? "bcnstv"
                                         : (two_axes ? "bnstv" : "bcnstv");
  plbox(bottom ? "bcnst" : "bcst", 0.0, 0, yopt, 0.0, 0);
  if (view != VIEW_ZOOM) {
    plschr(0.0, 0.85 * fg->chr);
    label_mtex("l", 5.2, 0.5, 0.5, p->left);
    plschr(0.0, fg->chr);
    /* the tag above the frame, left of it: the strip's letters start at its edge */
    label_mtex("t", 1.1, -0.012 / (vx1 - vx0), 1.0, p->tag);
  }
  if (bottom) label_mtex("b", 2.6, 0.5, 0.5, "time t [s]");
  draw_stage_lines(fg, t0, t1, lo, hi);
  for (int k = 0; k < p->n; ++k) /* the lines' cells first, thin, under the chambers */
    if (shown[k] && p->c[k].family >= 0) {
      draw_curve(fg, &p->c[k], CELL_WIDTH);
      if (fg->drawn && view != VIEW_ZOOM) ++fg->drawn[index];
    }
  for (int k = 0; k < p->n; ++k)
    if (shown[k] && !p->c[k].right && p->c[k].family < 0) {
      draw_curve(fg, &p->c[k], 1.0);
      if (fg->drawn && view != VIEW_ZOOM) ++fg->drawn[index];
    }
  draw_with(fg, p, 0);
  if (two_axes) {
    plwind(t0, t1, rlo, rhi);
    if (view != VIEW_MAIN) {
      plcol0(C_FG);
      plbox("", 0.0, 0, "cmstv", 0.0, 0);
      plschr(0.0, 0.85 * fg->chr);
      label_mtex("r", 5.2, 0.5, 0.5, p->right);
      plschr(0.0, fg->chr);
    }
    for (int k = 0; k < p->n; ++k)
      if (shown[k] && p->c[k].right) {
        draw_curve(fg, &p->c[k], 1.0);
        if (fg->drawn && view != VIEW_ZOOM) ++fg->drawn[index];
      }
    draw_with(fg, p, 1);
  }
}

/* One line of text centred at page x, its box's top at page height top; the height of the box
 * (page fraction). At the current character height. */
static double page_line(double x, double top, const char *text) {
  double w, h;
  labels_text_size(text, &w, &h);
  plvpor(0.0, 1.0, 0.0, 1.0);
  plwind(0.0, 1.0, 0.0, 1.0);
  plcol0(C_FG);
  label_text(PLOT_BOX_OUT, x, top - 0.55 / 1.37 * h, 1.0, 0.0, 0.5, text);
  return h;
}

static void draw(const void *ctx) {
  const figure *fg = ctx;
  if (fg->ncells > 0) { /* the lines' cells' colours, after the palette */
    plscmap0n(NCOLORS + fg->ncells);
    for (int i = 0; i < fg->ncells; ++i)
      plscol0(NCOLORS + i, fg->cell_rgb[i][0], fg->cell_rgb[i][1], fg->cell_rgb[i][2]);
  }
  pladv(0);
  plschr(0.0, fg->chr);
  /* the strips first: their rows set how much room the panels have */
  stage_strip strip[2];
  const int nviews = fg->zoom ? 2 : 1;
  if (fg->zoom) { /* the stages from the deceleration on are named over the zoom */
    const double td = fg->rep->stage[PNEU_STAGE_DECEL].t_start;
    strip_place(fg, &strip[0], VIEW_X0, VIEW_MAIN_X1, fg->t0, fg->t1, -INFINITY, td, 0,
                PNEU_STAGE_DECEL);
    strip_place(fg, &strip[1], VIEW_ZOOM_X0, VIEW_X1, fg->z0, fg->z1, td, INFINITY,
                PNEU_STAGE_DECEL, PNEU_STAGE_COUNT);
  } else {
    strip_place(fg, &strip[0], VIEW_X0, VIEW_X1, fg->t0, fg->t1, -INFINITY, INFINITY, 0,
                PNEU_STAGE_COUNT);
  }
  int rows = 0;
  for (int v = 0; v < nviews; ++v) rows = strip[v].rows > rows ? strip[v].rows : rows;
  const double rh = strip_row_height(fg);
  double y = 0.992;
  const double xc = 0.5 * (VIEW_X0 + VIEW_X1);
  if (fg->title) {
    plschr(0.0, 1.15 * fg->chr);
    y -= 1.15 * page_line(xc, y, fg->title);
    plschr(0.0, fg->chr);
  }
  if (fg->with_note[0]) {
    plschr(0.0, 0.85 * fg->chr);
    y -= 1.15 * page_line(xc, y, fg->with_note);
    plschr(0.0, fg->chr);
  }
  y -= rows * rh;
  for (int v = 0; v < nviews; ++v) strip_draw(fg, &strip[v], y, rh, rows);
  const double top = y - 0.004, bottom = 0.065, gap = 0.032;
  const int np = fg->npanels;
  const double h = (top - bottom - (np - 1) * gap) / (np > 0 ? np : 1);
  const double last_x1 = VIEW_X1;
  for (int i = 0; i < np; ++i) {
    const double ytop = top - i * (h + gap);
    const panel *p = &fg->panels[i];
    if (fg->zoom) {
      draw_view(fg, p, i, VIEW_X0, VIEW_MAIN_X1, ytop - h, ytop, VIEW_MAIN);
      draw_view(fg, p, i, VIEW_ZOOM_X0, VIEW_X1, ytop - h, ytop, VIEW_ZOOM);
    } else {
      draw_view(fg, p, i, VIEW_X0, VIEW_X1, ytop - h, ytop, VIEW_FULL);
    }
    PLFLT vx0, vx1, vy0, vy1;
    plgvpd(&vx0, &vx1, &vy0, &vy1);
    /* the legend starts at the same page x whatever the last view's width */
    draw_legend(fg, p, (last_x1 + 0.077 - vx1) / (vx1 - vx0));
  }
}

/* ---- the renderer ------------------------------------------------------------------------- */

/* cairo does not report write errors (a full disk gives a truncated file), so the finished file
 * is checked for its format's trailer: PNG IEND chunk, PDF %%EOF, SVG </svg>. 1 if complete. */
static int file_complete(const char *path, pneu_plot_format fmt) {
  FILE *f = fopen(path, "rb");
  if (!f) return 0;
  unsigned char tail[64];
  size_t n = 0;
  if (fseek(f, -(long)sizeof tail, SEEK_END) != 0) rewind(f);
  n = fread(tail, 1, sizeof tail, f);
  fclose(f);
  static const unsigned char iend[12] = {0, 0, 0, 0, 'I', 'E', 'N', 'D', 0xAE, 0x42, 0x60, 0x82};
  const char *mark = fmt == PNEU_PLOT_PDF ? "%%EOF" : "</svg>";
  if (fmt == PNEU_PLOT_PNG)
    return n >= sizeof iend && memcmp(tail + n - sizeof iend, iend, sizeof iend) == 0;
  size_t m = strlen(mark);
  for (size_t i = 0; i + m <= n; ++i)
    if (memcmp(tail + i, mark, m) == 0) return 1;
  return 0;
}


/* Check the path's extension and the size; fill pg. */
pneu_status plot_page_of(const char *path, const pneu_plot_options *opt, plot_page *pg,
                                pneu_error *err) {
  pneu_plot_format fmt = pneu_plot_format_of(path);
  if (fmt == PNEU_PLOT_NONE)
    return pneu_error_set(err, PNEU_EINVAL,
                          "cannot write plot %s: unknown format; the name must end in .png, "
                          ".svg or .pdf",
                          path);
  pneu_plot_options o;
  pneu_plot_default_options(&o);
  if (opt) o = *opt;
  pg->fmt = fmt;
  pg->w = o.width > 0 ? o.width : fmt == PNEU_PLOT_PDF ? 842 : 1600;
  pg->h = o.height > 0 ? o.height : fmt == PNEU_PLOT_PDF ? 595 : 1200;
  pg->title = NULL;
  if (o.title) {
    plot_text(o.title, pg->title_text, sizeof pg->title_text);
    pg->title = pg->title_text;
  }
  pg->background_only = o.background_only;
  pg->labels = o.labels;
  pg->units = o.units;
  pg->gauge = o.gauge && o.units == PNEU_UNITS_ENGINEERING;
  pg->p_atm = o.p_atm;
  if (pg->gauge && !(o.p_atm > 0))
    return pneu_error_set(err, PNEU_EINVAL, "cannot write plot %s: gauge pressures need p_atm > 0",
                          path);
  if (pg->w < 200 || pg->h < 150 || pg->w > 20000 || pg->h > 20000)
    return pneu_error_set(err, PNEU_EINVAL,
                          "cannot write plot %s: size %dx%d is outside 200x150 to 20000x20000",
                          path, pg->w, pg->h);
  const long long pixels = (long long)pg->w * pg->h;
  if (fmt == PNEU_PLOT_PNG && pixels > PNEU_PLOT_MAX_PIXELS) /* issue 21: 1.6 GB and 27 s */
    return pneu_error_set(err, PNEU_ELIMIT,
                          "cannot write plot %s: %dx%d is %lld pixels, more than %d (a PNG is "
                          "drawn in memory: a %lld MB image); SVG and PDF have no such limit",
                          path, pg->w, pg->h, pixels, PNEU_PLOT_MAX_PIXELS, 4 * pixels >> 20);
  return PNEU_OK;
}

/* Data line width for a page. PLplot's default character height already follows the page size,
 * so one character scale suits every size; lines are absolute (cairo: 72 units per inch) and
 * are scaled to a 1600x1200 page. */
double plot_line_width(const plot_page *pg) {
  double diag = sqrt((double)pg->w * pg->w + (double)pg->h * pg->h) / 2000.0;
  return fmax(0.8, 2.0 * diag);
}


/* Open a private PLplot stream on a temporary file next to path, draw, close it, check that the
 * file is complete and rename it over path. The one place that touches files and PLplot's
 * global state; a failure leaves no file and path as it was. */
pneu_status plot_render(const char *path, const plot_page *pg, plot_draw_fn draw_fn,
                               const void *ctx, pneu_error *err) {
  if (!device_available(devices[pg->fmt]))
    return pneu_error_set(err, PNEU_EIO,
                          "cannot write plot %s: PLplot device %s is not available (install "
                          "plplot-driver-cairo)",
                          path, devices[pg->fmt]);
  if (pg->fmt == PNEU_PLOT_PNG) {
    /* cairo's image (4 bytes a pixel) and the PNG encoder's copy: without the memory PLplot's
     * driver fails unchecked (an incomplete file, even a crash), so ask first and name it */
    const size_t need = (size_t)pg->w * (size_t)pg->h * 8;
    void *probe = malloc(need);
    if (!probe)
      return pneu_error_set(err, PNEU_ENOMEM,
                            "cannot write plot %s: out of memory for a %dx%d image (%zu MB)",
                            path, pg->w, pg->h, need >> 20);
    free(probe);
  }
  pneu_tmpfile t;
  pneu_status st = pneu_tmp_create(&t, path, "plot", NULL, err);
  if (st != PNEU_OK) return st;
  /* PLplot's handlers are global: ours are installed for this call only (NULL restores
   * PLplot's defaults for the caller's own use of PLplot). */
  plot_message[0] = '\0';
  static char pl_errmsg[512]; /* PLplot's abort message buffer: silences its printing */
  static PLINT pl_errcode;
  plot_quiet quiet;
  quiet_begin(&quiet);
  plsexit(plot_on_exit);
  plsabort(plot_on_abort);
  PLINT old_stream = 0, stream = -1;
  plgstrm(&old_stream);
  plmkstrm(&stream);
  if (stream < 0) {
    plsexit(NULL);
    plsabort(NULL);
    char said[2];
    quiet_end(&quiet, said, sizeof said);
    pneu_tmp_abort(&t);
    return pneu_error_set(err, PNEU_EIO, "cannot write plot %s: no free PLplot stream", path);
  }
  pl_errcode = 0;
  pl_errmsg[0] = '\0';
  plsError(&pl_errcode, pl_errmsg);
  plsdev(devices[pg->fmt]);
  plsfnam(t.tmp);
  plspage(0.0, 0.0, pg->w, pg->h, 0, 0);
  plscmap0n(NCOLORS);
  for (int i = 0; i < NCOLORS; ++i) plscol0(i, palette[i][0], palette[i][1], palette[i][2]);

  labels_reset();
  if (setjmp(plot_escape) == 0) {
    plot_armed = 1;
    plinit();
    if (pg->background_only)
      pladv(0);
    else
      draw_fn(ctx);
    plend1();
    plot_armed = 0;
  } else {
    /* PLplot called plexit(): the stream is abandoned, not ended (ending it could exit) */
    plot_armed = 0;
  }
  plsstrm(old_stream);
  plsexit(NULL);
  plsabort(NULL);
  char said[256];
  quiet_end(&quiet, said, sizeof said);
  if (!plot_message[0] && pl_errcode) keep_message(pl_errmsg[0] ? pl_errmsg : said);

  if (plot_message[0] || !file_complete(t.tmp, pg->fmt)) {
    st = pneu_error_set(err, PNEU_EIO, "cannot write plot %s: %s", path,
                        plot_message[0] ? plot_message
                                        : "the file PLplot wrote is incomplete (disk full?)");
    pneu_tmp_abort(&t);
    return st;
  }
  st = pneu_tmp_commit(&t, "plot", err);
  if (st == PNEU_OK) st = labels_write(pg->labels, pg->w, pg->h, err);
  if (st == PNEU_OK) pneu_error_clear(err);
  return st;
}

/* ---- the Fig. 6 writer -------------------------------------------------------------------- */

/* The zoom on the end of the motion, for a long stroke: from a little before the slow-down
 * command (the deceleration's start) to a little past the stop, beside the whole axis, when
 * that span is less than a fifth of the axis (the reference cycle's is a third: no zoom; a
 * 3 m stroke's 14 %). */
static void figure_zoom(figure *fg) {
  fg->zoom = 0;
  const pneu_stage_report *dec = &fg->rep->stage[PNEU_STAGE_DECEL];
  const double te = stop_time(fg);
  if (!dec->present || !isfinite(te)) return;
  const double span = te - dec->t_start, axis = fg->t1 - fg->t0;
  if (!(span > 0) || span >= 0.2 * axis) return;
  fg->z0 = fmax(fg->t0, dec->t_start - 0.05 * span);
  fg->z1 = fmin(fg->t1, te + 0.12 * span);
  fg->zoom = fg->z1 > fg->z0;
}

/* The figure of Fig. 6 being drawn (20 kB of panels: not on the stack; PLplot is not
 * reentrant anyway), its report if it analysed one, its curves drawn per panel. */
static figure fig6;
static pneu_report fig6_own_report;
static int fig6_drawn[NKINDS];

/* Check the traces and set up fig6 for page pg (its scratch allocated: fig6_free). */
static pneu_status fig6_setup(const pneu_plot_trajectory *tj, int n, const pneu_report *rep,
                              const char *path, const plot_page *pg, int count_drawn,
                              pneu_error *err) {
  if (!tj || n < 1 || !tj[0].tr || !path || !*path)
    return pneu_error_set(err, PNEU_EINVAL, "write plot: no trace or no output path");
  if (n > PNEU_PLOT_MAX_TRAJECTORIES)
    return pneu_error_set(err, PNEU_EINVAL, "cannot write plot %s: %d traces, expected 1 to %d",
                          path, n, PNEU_PLOT_MAX_TRAJECTORIES);
  const pneu_trace *tr = tj[0].tr;
  pneu_status st;
  size_t rows = 0;
  double t0 = INFINITY, t1 = -INFINITY;
  for (int k = 0; k < n; ++k) {
    const pneu_trace *t = tj[k].tr;
    if (!t || t->rows < 2 || !t->data)
      return pneu_error_set(err, PNEU_EINVAL, "cannot write plot %s: the trace%s has %zu rows, "
                            "need 2", path, k ? " given with it" : "", t ? t->rows : (size_t)0);
    const double a = pneu_trace_row(t, 0)[PNEU_COL_TIME], b = pneu_trace_row(t, t->rows - 1)[PNEU_COL_TIME];
    if (!isfinite(a) || !isfinite(b) || !(b > a))
      return pneu_error_set(err, PNEU_EINVAL,
                            "cannot write plot %s: time runs from %g to %g s; need an interval",
                            path, a, b);
    t0 = fmin(t0, a), t1 = fmax(t1, b);
    if (t->rows > rows) rows = t->rows;
  }
  if (!rep) {
    st = pneu_report_analyse(tr, NULL, &fig6_own_report, err);
    if (st != PNEU_OK) return st;
    rep = &fig6_own_report;
  }

  memset(&fig6, 0, sizeof fig6);
  memset(fig6_drawn, 0, sizeof fig6_drawn);
  fig6.tr = tr, fig6.rep = rep, fig6.title = pg->title, fig6.t0 = t0, fig6.t1 = t1, fig6.chr = 0.7;
  fig6.line_width = plot_line_width(pg);
  fig6.drawn = count_drawn ? fig6_drawn : NULL;
  fig6.nwith = n - 1;
  for (int k = 1; k < n; ++k) fig6.with[k - 1] = tj[k].tr;
  if (n > 1) { /* which trace is which line style */
    static const char *const style[] = {"solid", "dashed", "long dashes", "dash-dot"};
    size_t len = 0;
    for (int k = 0; k < n && len + 1 < sizeof fig6.with_note; ++k) {
      char label[256], dflt[32];
      snprintf(dflt, sizeof dflt, "trace %d", k + 1);
      plot_text(tj[k].label ? tj[k].label : dflt, label, sizeof label);
      int w = snprintf(fig6.with_note + len, sizeof fig6.with_note - len, "%s%s: %s",
                       k ? "    " : "", style[k % 4], label);
      if (w < 0) break;
      len += (size_t)w;
      if (len >= sizeof fig6.with_note) len = sizeof fig6.with_note - 1;
    }
  }
  fig6.nmark = phase_marks(tr, fig6.mark);
  { /* the pressure and temperature axes in the unit set, through the one table */
    const int eng = pg->units == PNEU_UNITS_ENGINEERING;
    pneu_unit_out pu, tu;
    pneu_unit_out_of("Pa", PNEU_UNITS_ENGINEERING, pg->gauge, pg->p_atm, &pu);
    pneu_unit_out_of("K", eng ? PNEU_UNITS_ENGINEERING : PNEU_UNITS_SI, 0, 0, &tu);
    fig6.p_offset = -pu.zero; /* [Pa]: times the columns' plot scale (1e-5, bar) */
    fig6.t_offset = tu.offset;
    snprintf(fig6.p_axis, sizeof fig6.p_axis, "pressure [bar, %s]",
             pu.gauge ? "gauge" : "absolute");
    snprintf(fig6.t_axis, sizeof fig6.t_axis, "temperature [%s]",
             strcmp(tu.name, "degC") == 0 ? "°C" : tu.name);
  }
  figure_panels(&fig6);
  figure_zoom(&fig6);
  fig6.xs = malloc(rows * sizeof *fig6.xs);
  fig6.ys = malloc(rows * sizeof *fig6.ys);
  if (!fig6.xs || !fig6.ys) {
    free(fig6.xs);
    free(fig6.ys);
    fig6.xs = fig6.ys = NULL;
    return pneu_error_set(err, PNEU_ENOMEM, "write plot %s: out of memory", path);
  }
  return PNEU_OK;
}

static void fig6_free(void) {
  free(fig6.xs);
  free(fig6.ys);
  fig6.xs = fig6.ys = NULL;
}

static pneu_status fig6_write(const pneu_plot_trajectory *tj, int n, const pneu_report *rep,
                              const char *path, const pneu_plot_options *opt,
                              pneu_plot_layout *layout, pneu_error *err) {
  if (layout) memset(layout, 0, sizeof *layout);
  if (!tj || n < 1 || !tj[0].tr || !path || !*path)
    return pneu_error_set(err, PNEU_EINVAL, "write plot: no trace or no output path");
  plot_page pg;
  pneu_status st = plot_page_of(path, opt, &pg, err);
  if (st != PNEU_OK) return st;
  if ((st = fig6_setup(tj, n, rep, path, &pg, layout != NULL, err))) return st;
  st = plot_render(path, &pg, draw, &fig6, err);
  if (layout && st == PNEU_OK) layout_of(&fig6, fig6_drawn, layout);
  fig6_free();
  return st;
}

/* ---- a document: pages of text and Fig. 6 (pneu_plot_document) ---------------------------- */

typedef struct document {
  const pneu_plot_text_page *pages;
  int npages, figure_at;
  double chr;
} document;

/* Cell text for PLplot, cut (with "...") to fit width w [page fraction] at the current
 * character height. */
static void fit_cell(const char *in, size_t len, double w, char *out, size_t size) {
  char raw[512];
  snprintf(raw, sizeof raw, "%.*s", (int)(len < sizeof raw - 1 ? len : sizeof raw - 1), in);
  plot_text(raw, out, size);
  double tw, th;
  labels_text_size(out, &tw, &th);
  if (tw <= w) return;
  char cut[512];
  size_t n = strlen(raw);
  while (n > 0) {
    --n;
    while (n > 0 && ((unsigned char)raw[n] & 0xC0) == 0x80) --n; /* whole characters */
    snprintf(cut, sizeof cut, "%.*s...", (int)n, raw);
    plot_text(cut, out, size);
    labels_text_size(out, &tw, &th);
    if (tw <= w) return;
  }
  out[0] = '\0';
}

/* One text page's lines, as many physical pages as they need (the heading "(continued)" on the
 * next ones). */
static void draw_text_page(const document *d, const pneu_plot_text_page *tp) {
  const double x0 = 0.05, x1 = 0.95, y0 = 0.05, y1 = 0.90;
  int line = 0, part = 0;
  do {
    pladv(0);
    plvpor(x0, x1, y0, y1);
    plwind(0.0, 1.0, 0.0, 1.0);
    plcol0(C_FG);
    plschr(0.0, 1.2 * d->chr);
    char head[600], clean[700];
    snprintf(head, sizeof head, "%s%s", tp->heading ? tp->heading : "",
             part ? " (continued)" : "");
    plot_text(head, clean, sizeof clean);
    plmtex("t", 2.0, 0.0, 0.0, clean);
    plschr(0.0, d->chr);
    double tw, th;
    labels_text_size("Ag", &tw, &th);
    const double lh = 1.25 * th / (y1 - y0); /* a line, in window units */
    double y = 1.0 - lh;
    for (; line < tp->nlines && y >= 0.0; ++line, y -= lh) {
      const char *c = tp->lines[line];
      for (int col = 0; col < tp->ntabs && c; ++col) {
        const char *tab = strchr(c, '\t');
        const size_t len = tab ? (size_t)(tab - c) : strlen(c);
        const double left = tp->tabs[col], right = col + 1 < tp->ntabs ? tp->tabs[col + 1] : 1.0;
        char cell[700];
        fit_cell(c, len, (right - left - 0.01) * (x1 - x0), cell, sizeof cell);
        plptex(left, y, 1.0, 0.0, 0.0, cell);
        c = tab ? tab + 1 : NULL;
      }
    }
    ++part;
  } while (line < tp->nlines);
}

/* A page with a drawing (the circuit's, pneu_graph_drawing): the heading, then the drawing's
 * strokes scaled to the page below it (the same scale in x and y, at the top, centred), its
 * texts as text in the colour and size of each. One colour of cmap0 is borrowed for the strokes
 * and given back. */
static void draw_drawing_page(const document *d, const pneu_plot_text_page *tp) {
  const pneu_drawing *g = tp->drawing;
  const double x0 = 0.05, x1 = 0.95, y0 = 0.05, y1 = 0.90;
  pladv(0);
  plvpor(x0, x1, y0, y1);
  plcol0(C_FG);
  plschr(0.0, 1.2 * d->chr);
  char clean[700];
  plot_text(tp->heading ? tp->heading : "", clean, sizeof clean);
  plmtex("t", 2.0, 0.0, 0.0, clean);
  if (!(g->width > 0) || !(g->height > 0)) return;
  PLFLT sx0, sx1, sy0, sy1;
  plgspa(&sx0, &sx1, &sy0, &sy1); /* the page [mm] */
  const double vw = (x1 - x0) * (sx1 - sx0), vh = (y1 - y0) * (sy1 - sy0);
  const double mm = fmin(vw / g->width, vh / g->height); /* one point of the drawing [mm] */
  const double ww = vw / mm, wh = vh / mm;
  plwind(-(ww - g->width) / 2, g->width + (ww - g->width) / 2, g->height - wh, g->height);
  PLINT r0, g0, b0;
  plgcol0(C_STAGE, &r0, &g0, &b0);
  PLFLT def, ht;
  plgchr(&def, &ht);
  for (int i = 0; i < g->nops; ++i) {
    const pneu_draw_op *op = &g->ops[i];
    plscol0(C_STAGE, op->rgb[0], op->rgb[1], op->rgb[2]);
    plcol0(C_STAGE);
    if (op->kind == PNEU_DRAW_LINE && op->n >= 2) {
      plwidth(0.8);
      plline(op->n, op->x, op->y);
    } else if (op->kind == PNEU_DRAW_FILL && op->n >= 3) {
      plfill(op->n, op->x, op->y);
    } else if (op->kind == PNEU_DRAW_TEXT && op->text && def > 0) {
      /* a capital is about 0.7 of the font size; PLplot's reference is half its height up */
      const double cap = 0.7 * op->size;
      plschr(0.0, cap * mm / def);
      plot_text(op->text, clean, sizeof clean);
      plptex(op->x[0], op->y[0] + 0.5 * cap, 1.0, 0.0, op->align, clean);
    }
  }
  plscol0(C_STAGE, r0, g0, b0);
  plschr(0.0, d->chr);
}

static void draw_document(const void *ctx) {
  const document *d = ctx;
  for (int i = 0; i <= d->npages; ++i) {
    if (i == d->figure_at) draw(&fig6);
    if (i < d->npages && d->pages[i].drawing) draw_drawing_page(d, &d->pages[i]);
    else if (i < d->npages) draw_text_page(d, &d->pages[i]);
  }
}

pneu_status pneu_plot_document(const pneu_plot_text_page *pages, int npages, int figure_at,
                               const pneu_trace *tr, const pneu_report *rep, const char *path,
                               const pneu_plot_options *opt, pneu_error *err) {
  if ((!pages && npages > 0) || npages < 0 || !path || !*path || (figure_at >= 0 && !tr))
    return pneu_error_set(err, PNEU_EINVAL, "write document: no pages, trace or path");
  plot_page pg;
  pneu_status st = plot_page_of(path, opt, &pg, err);
  if (st != PNEU_OK) return st;
  if (pg.fmt != PNEU_PLOT_PDF)
    return pneu_error_set(err, PNEU_EINVAL, "cannot write %s: a document of pages is a PDF "
                          "(the name must end in .pdf)", path);
  for (int i = 0; i < npages; ++i)
    if (pages[i].ntabs < 1 || pages[i].ntabs > 16 || (pages[i].nlines > 0 && !pages[i].lines))
      return pneu_error_set(err, PNEU_EINVAL, "cannot write %s: page %d has %d columns "
                            "(1 to 16)", path, i + 1, pages[i].ntabs);
  const int fig = figure_at >= 0 && figure_at <= npages;
  if (fig) {
    const pneu_plot_trajectory tj = {tr, NULL};
    if ((st = fig6_setup(&tj, 1, rep, path, &pg, 0, err))) return st;
  }
  document d = {pages, npages, fig ? figure_at : -1, 0.55};
  st = plot_render(path, &pg, draw_document, &d, err);
  if (fig) fig6_free();
  return st;
}

pneu_status pneu_plot_write(const pneu_trace *tr, const pneu_report *rep, const char *path,
                            const pneu_plot_options *opt, pneu_error *err) {
  return pneu_plot_write_layout(tr, rep, path, opt, NULL, err);
}

pneu_status pneu_plot_write_layout(const pneu_trace *tr, const pneu_report *rep, const char *path,
                                   const pneu_plot_options *opt, pneu_plot_layout *layout,
                                   pneu_error *err) {
  const pneu_plot_trajectory tj = {tr, NULL};
  return fig6_write(&tj, 1, rep, path, opt, layout, err);
}

pneu_status pneu_plot_write_overlay(const pneu_plot_trajectory *tj, int n,
                                    const pneu_report *rep, const char *path,
                                    const pneu_plot_options *opt, pneu_error *err) {
  return fig6_write(tj, n, rep, path, opt, NULL, err);
}

/* ---- the drawing kit the studies' charts share (src/io/plot_kit.h) ------------------------ */

void plot_fill_rect(double x0, double y0, double x1, double y1) {
  PLFLT x[4] = {x0, x1, x1, x0}, y[4] = {y0, y0, y1, y1};
  plfill(4, x, y);
}

/* An entry: a line (style > 0), a symbol (not NULL) and/or a filled box (box_color >= 0). */
void plot_legend_add(plot_legend *l, const char *text, int color, int style, double width,
                     const char *symbol, int box_color) {
  if (l->n >= LEGEND_MAX) return;
  int k = l->n++;
  l->opt[k] = (style > 0 ? PL_LEGEND_LINE : 0) | (symbol ? PL_LEGEND_SYMBOL : 0) |
              (box_color >= 0 ? PL_LEGEND_COLOR_BOX : 0);
  if (!l->opt[k]) l->opt[k] = PL_LEGEND_NONE;
  l->text_colors[k] = C_FG;
  l->text[k] = text;
  l->line_colors[k] = color;
  l->line_styles[k] = style > 0 ? style : 1;
  l->line_widths[k] = width;
  l->symbol_colors[k] = color;
  l->symbol_numbers[k] = style > 0 ? 2 : 1;
  l->symbol_scales[k] = style > 0 ? 0.6 : 1.0; /* markers on a line are small */
  l->symbols[k] = symbol ? symbol : "";
  l->box_colors[k] = box_color >= 0 ? box_color : C_BG;
  l->box_patterns[k] = 0;
  l->box_scales[k] = 0.8;
  l->box_line_widths[k] = 1.0;
}

/* The legend to the right of the viewport, `gap` beyond it (normalised viewport units),
 * centred vertically. */
void plot_legend_draw(const plot_legend *l, double chr, double gap) {
  if (l->n == 0) return;
  PLFLT w, h;
  /* pllegend's text_scale is relative to the default character height, not the current one;
   * no box: PLplot sizes it with Hershey metrics, narrower than the cairo fonts drawn */
  pllegend(&w, &h, 0, PL_POSITION_RIGHT | PL_POSITION_OUTSIDE | PL_POSITION_VIEWPORT,
           gap, 0.0, 0.06, C_BG, C_FG, 1, 0, 0, l->n, l->opt, 0.8, 0.85 * chr, 2.0, 0.0,
           l->text_colors, l->text, l->box_colors, l->box_patterns, l->box_scales,
           l->box_line_widths, l->line_colors, l->line_styles, l->line_widths, l->symbol_colors,
           l->symbol_scales, l->symbol_numbers, l->symbols);
  record_legend(h, 0, gap, 0.06, 0.8, 0.85 * chr, l->text, l->n, chr);
}

/* Glyphs at n points, in color, at scale × the character height. */
void plot_glyphs(PLINT n, const PLFLT *x, const PLFLT *y, const char *glyph, int color,
                 double scale, double chr) {
  if (n <= 0) return;
  plcol0(color);
  plschr(0.0, scale * chr);
  plstring(n, x, y, glyph);
  plschr(0.0, chr);
}

/* ---- Fig. 1: the phase plane of the trajectories, with their time histories --------------- */


typedef struct phase_fig {
  const pneu_plot_trajectory *tj;
  int n;
  double target, accuracy;
  const char *title;
  double t1, x_hi, v_lo, v_hi, p_lo, p_hi; /* ranges */
  double p_off;                      /* [bar] added to a pressure in bar: -p_atm if gauge */
  char p_axis[48];                   /* its axis's title */
  double z0, z1, zv;                 /* the zoom on the end of the motion: x [mm], v max */
  phase_mark mark[PNEU_PLOT_MAX_TRAJECTORIES][PHASE_MAX_MARKS];
  int nmark[PNEU_PLOT_MAX_TRAJECTORIES];
  double chr, line_width;
  char label[PNEU_PLOT_MAX_TRAJECTORIES][256]; /* the labels made safe for PLplot */
  PLFLT *xs, *ys; /* scratch */
} phase_fig;

static int phase_color(int k) { return C_CURVE + (k == 0 ? 1 : k == 1 ? 0 : k); }

/* One polyline of column cy (scaled) against column cx (scaled) of trajectory k. */
static void phase_line(const phase_fig *f, int k, int cx, double sx, int cy, double sy,
                       int style) {
  plcol0(phase_color(k));
  trace_line(f->tj[k].tr, cx, sx, cy, sy, 0.0, style, f->line_width, f->xs, f->ys);
}

/* The marks of trajectory k at (x or t, v or x): with_t selects the time axis. */
/* Where a mark's letter may go, in order, as offsets from the mark in letter heights (x, y):
 * above (the first trajectory) or below (the others) first, then beside, then further out. */
static const double mark_offsets[][2] = {
    {0.0, 1.0},  {0.9, 0.9},   {-0.9, 0.9}, {1.3, 0.0},  {-1.3, 0.0}, {0.0, -1.0},
    {0.9, -0.9}, {-0.9, -0.9}, {0.0, 2.0},  {0.0, -2.0}, {2.4, 0.0},  {-2.4, 0.0},
    {1.5, 1.8},  {-1.5, 1.8},  {1.5, -1.8}, {-1.5, -1.8}};
#define NMARK_OFFSETS ((int)(sizeof mark_offsets / sizeof mark_offsets[0]))

/* The marks of trajectory k on the phase plane (x, v) in the current window: a dot each, and
 * its letter where it overlaps no label drawn so far and stays inside the frame (the first
 * free place of mark_offsets); a letter that an earlier trajectory already wrote at the same
 * place (the common start A) is written once. */
static void phase_draw_marks(const phase_fig *f, int k) {
  PLFLT wx0, wx1, wy0, wy1;
  plgvpw(&wx0, &wx1, &wy0, &wy1);
  plschr(0.0, 0.9 * f->chr);
  double lw, lh;
  labels_text_size("E", &lw, &lh);
  for (int j = 0; j < f->nmark[k]; ++j) {
    const phase_mark *m = &f->mark[k][j];
    PLFLT px = 1e3 * m->x, py = m->v;
    const double mx = 0.01 * (wx1 - wx0), my = 0.01 * (wy1 - wy0);
    if (px < wx0 - mx || px > wx1 + mx || py < wy0 - my || py > wy1 + my)
      continue; /* outside this view (the zoom) */
    plot_glyphs(1, &px, &py, "●", phase_color(k), 0.7, f->chr);
    plschr(0.0, 0.9 * f->chr);
    double gx, gy; /* the mark on the page */
    labels_world_to_page(px, py, &gx, &gy);
    int dup = 0;
    for (int q = 0; q < k && !dup; ++q)
      for (int i = 0; i < f->nmark[q]; ++i) {
        double qx, qy;
        labels_world_to_page(1e3 * f->mark[q][i].x, f->mark[q][i].v, &qx, &qy);
        if (strcmp(f->mark[q][i].letter, m->letter) == 0 && fabs(qx - gx) < 0.5 * lw &&
            fabs(qy - gy) < 0.3 * lh)
          dup = 1;
      }
    if (dup) continue;
    const double flip = k == 0 ? 1.0 : -1.0; /* the others' letters below first */
    plot_box b;
    double wx = px, wy = py;
    for (int c = 0; c < NMARK_OFFSETS; ++c) {
      labels_page_to_world(gx + mark_offsets[c][0] * lw, gy + flip * mark_offsets[c][1] * lh,
                           &wx, &wy);
      labels_box_at(wx, wy, 0.5, m->letter, &b);
      if (labels_free(&b, labels_current_frame())) break;
      if (c == NMARK_OFFSETS - 1) /* nowhere free: the first place (the check will say) */
        labels_page_to_world(gx, gy + flip * lh, &wx, &wy);
    }
    plcol0(C_FG);
    label_ptex(wx, wy, 1.0, 0.0, 0.5, m->letter);
  }
  plschr(0.0, f->chr);
}

static void phase_small_panel(const phase_fig *f, double x0, double x1, double y0, double y1,
                              double lo, double hi, const char *tag, const char *ylabel) {
  plvpor(x0, x1, y0, y1);
  plwind(0.0, f->t1, lo, hi);
  labels_frame();
  plcol0(C_GRID);
  plbox("g", 0.0, 0, "g", 0.0, 0);
  plcol0(C_FG);
  plbox("bcnst", 0.0, 0, "bcnstv", 0.0, 0);
  plschr(0.0, 0.85 * f->chr);
  label_mtex("l", 4.2, 0.5, 0.5, ylabel);
  label_mtex("b", 3.2, 0.5, 0.5, "time t [s]");
  plschr(0.0, f->chr);
  label_mtex("t", 0.9, 0.0, 0.0, tag);
}

/* A phase-plane panel over [x0, x1] mm × [v0, v1] m/s in viewport (a, b) × (c, d). */
static void phase_legend(const phase_fig *f);

static void phase_plane(const phase_fig *f, double a, double b, double c, double d, double x0,
                        double x1, double v0, double v1, const char *tag, int with_legend) {
  plvpor(a, b, c, d);
  plwind(x0, x1, v0, v1);
  labels_frame();
  plcol0(C_GRID);
  plbox("g", 0.0, 0, "g", 0.0, 0);
  plcol0(C_FG);
  plbox("bcnst", 0.0, 0, "bcnstv", 0.0, 0);
  plschr(0.0, 0.85 * f->chr);
  label_mtex("l", 4.2, 0.5, 0.5, "speed v [m/s]");
  label_mtex("b", 3.0, 0.5, 0.5, "position x [mm]");
  plschr(0.0, f->chr);
  label_mtex("t", 0.9, 0.0, 0.0, tag);
  if (isfinite(f->target)) {
    plcol0(C_STAGE);
    pllsty(2);
    pljoin(1e3 * f->target, v0, 1e3 * f->target, v1);
    if (isfinite(f->accuracy) && 2e3 * f->accuracy > 0.004 * (x1 - x0)) { /* visible apart */
      pllsty(3);
      pljoin(1e3 * (f->target - f->accuracy), v0, 1e3 * (f->target - f->accuracy), v1);
      pljoin(1e3 * (f->target + f->accuracy), v0, 1e3 * (f->target + f->accuracy), v1);
    }
    pllsty(1);
    plschr(0.0, 0.8 * f->chr);
    label_ptex(1e3 * f->target, v1 - 0.04 * (v1 - v0), 0.0, 0.0, 1.05, "target X");
    plschr(0.0, f->chr);
  }
  for (int k = 0; k < f->n; ++k) phase_line(f, k, PNEU_COL_X, 1e3, PNEU_COL_V, 1.0, 1);
  if (with_legend) phase_legend(f);
  for (int k = 0; k < f->n; ++k) phase_draw_marks(f, k);
}

/* The trajectories' legend, inside the current frame at the bottom, below the speed's
 * plateau. */
static void phase_legend(const phase_fig *f) {
  PLINT opt[PNEU_PLOT_MAX_TRAJECTORIES], tc[PNEU_PLOT_MAX_TRAJECTORIES],
      lc[PNEU_PLOT_MAX_TRAJECTORIES], ls[PNEU_PLOT_MAX_TRAJECTORIES];
  PLFLT lw[PNEU_PLOT_MAX_TRAJECTORIES];
  const char *text[PNEU_PLOT_MAX_TRAJECTORIES];
  for (int k = 0; k < f->n; ++k) {
    opt[k] = PL_LEGEND_LINE;
    tc[k] = C_FG;
    lc[k] = phase_color(k);
    ls[k] = 1;
    lw[k] = f->line_width;
    text[k] = f->label[k];
  }
  PLFLT w, h;
  pllegend(&w, &h, PL_LEGEND_BACKGROUND | PL_LEGEND_BOUNDING_BOX,
           PL_POSITION_BOTTOM | PL_POSITION_INSIDE | PL_POSITION_VIEWPORT, 0.0, 0.08, 0.05,
           C_BG, C_GRID, 1, 0, 0, f->n, opt, 0.8, 0.85 * f->chr, 1.8, 0.0, tc, text, NULL,
           NULL, NULL, NULL, lc, ls, lw, NULL, NULL, NULL, NULL);
  record_legend(h, 1, 0.08, 0.05, 0.8, 0.85 * f->chr, text, f->n, f->chr);
}

static void draw_phase(const void *ctx) {
  const phase_fig *f = ctx;
  pladv(0);
  plschr(0.0, f->chr);
  const double top = f->title ? 0.925 : 0.96, bot = 0.555;
  /* (a) the whole motion, (a') its end, where the trajectories differ */
  phase_plane(f, 0.07, 0.47, bot, top, 0.0, f->x_hi, f->v_lo, f->v_hi, "(a) phase plane", 1);
  if (f->title) {
    plcol0(C_FG);
    plschr(0.0, 1.15 * f->chr);
    label_mtex("t", 2.4, 1.1, 0.5, f->title);
    plschr(0.0, f->chr);
  }
  phase_plane(f, 0.56, 0.97, bot, top, f->z0, f->z1, f->v_lo, f->zv,
              "(a') near the target", 0);

  /* (b) position, (c) speed, (d) chamber pressures over time */
  const double y0 = 0.085, y1 = 0.415;
  phase_small_panel(f, 0.07, 0.32, y0, y1, 0.0, f->x_hi, "(b) position", "x [mm]");
  for (int k = 0; k < f->n; ++k) phase_line(f, k, PNEU_COL_TIME, 1.0, PNEU_COL_X, 1e3, 1);
  phase_small_panel(f, 0.40, 0.65, y0, y1, f->v_lo, f->v_hi, "(c) speed", "v [m/s]");
  for (int k = 0; k < f->n; ++k) phase_line(f, k, PNEU_COL_TIME, 1.0, PNEU_COL_V, 1.0, 1);
  phase_small_panel(f, 0.73, 0.98, y0, y1, f->p_lo, f->p_hi, "(d) P₁ solid, P₂ dashed",
                    f->p_axis);
  for (int k = 0; k < f->n; ++k) {
    plcol0(phase_color(k));
    trace_line(f->tj[k].tr, PNEU_COL_TIME, 1.0, PNEU_COL_P1, 1e-5, f->p_off, 1, f->line_width,
               f->xs, f->ys);
    trace_line(f->tj[k].tr, PNEU_COL_TIME, 1.0, PNEU_COL_P2, 1e-5, f->p_off, 2, f->line_width,
               f->xs, f->ys);
  }
}

pneu_status pneu_plot_phase(const pneu_plot_trajectory *tj, int n, double target, double accuracy,
                            const char *path, const pneu_plot_options *opt, pneu_error *err) {
  if (!tj || !path || !*path)
    return pneu_error_set(err, PNEU_EINVAL, "write phase plot: no trajectories or no path");
  if (n < 1 || n > PNEU_PLOT_MAX_TRAJECTORIES)
    return pneu_error_set(err, PNEU_EINVAL, "cannot write plot %s: %d trajectories, expected 1 "
                          "to %d", path, n, PNEU_PLOT_MAX_TRAJECTORIES);
  plot_page pg;
  pneu_status st = plot_page_of(path, opt, &pg, err);
  if (st != PNEU_OK) return st;
  phase_fig f;
  memset(&f, 0, sizeof f);
  f.tj = tj;
  f.n = n;
  f.target = target;
  f.accuracy = accuracy > 0 ? accuracy : NAN;
  f.title = pg.title;
  f.chr = 0.7;
  f.line_width = plot_line_width(&pg);
  size_t rows = 0;
  double xmax = isfinite(target) ? target : 0.0, vmin = 0.0, vmax = 0.0, pmax = 0.0, t1 = 0.0;
  for (int k = 0; k < n; ++k) {
    const pneu_trace *tr = tj[k].tr;
    if (!tr || tr->rows < 2 || !tr->data)
      return pneu_error_set(err, PNEU_EINVAL, "cannot write plot %s: trajectory %d has %zu rows, "
                            "need 2", path, k + 1, tr ? tr->rows : (size_t)0);
    if (tr->rows > rows) rows = tr->rows;
    for (size_t i = 0; i < tr->rows; ++i) {
      const double *row = pneu_trace_row(tr, i);
      if (isfinite(row[PNEU_COL_TIME])) t1 = fmax(t1, row[PNEU_COL_TIME]);
      if (isfinite(row[PNEU_COL_X])) xmax = fmax(xmax, row[PNEU_COL_X]);
      if (isfinite(row[PNEU_COL_V])) vmin = fmin(vmin, row[PNEU_COL_V]), vmax = fmax(vmax, row[PNEU_COL_V]);
      if (isfinite(row[PNEU_COL_P1])) pmax = fmax(pmax, row[PNEU_COL_P1]);
      if (isfinite(row[PNEU_COL_P2])) pmax = fmax(pmax, row[PNEU_COL_P2]);
    }
    f.nmark[k] = phase_marks(tr, f.mark[k]);
    char dflt[32];
    snprintf(dflt, sizeof dflt, "trajectory %d", k + 1);
    plot_text(tj[k].label ? tj[k].label : dflt, f.label[k], sizeof f.label[k]);
  }
  if (!(t1 > 0))
    return pneu_error_set(err, PNEU_EINVAL, "cannot write plot %s: the traces span no time", path);
  f.t1 = t1;
  f.x_hi = 1.05e3 * fmax(xmax, 1e-3);
  /* the zoom: from a little before the first command after A to past the furthest point */
  double zx = xmax;
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < f.nmark[k]; ++j)
      if (strcmp(f.mark[k][j].letter, "A") != 0) zx = fmin(zx, f.mark[k][j].x);
  const double zs = fmax(xmax - zx, 1e-3);
  f.z0 = 1e3 * (zx - 0.25 * zs);
  f.z1 = 1e3 * (xmax + 0.08 * zs);
  const double vs = fmax(vmax - vmin, 1e-3);
  f.v_lo = vmin - 0.08 * vs;
  f.v_hi = vmax + 0.12 * vs;
  /* pressures in bar absolute from 0, or (a gauge set) in bar gauge from absolute zero */
  f.p_off = pg.gauge ? -1e-5 * pg.p_atm : 0.0;
  f.p_lo = f.p_off;
  f.p_hi = 1.08e-5 * fmax(pmax, 1.0) + f.p_off;
  snprintf(f.p_axis, sizeof f.p_axis, "%s", pg.gauge ? "pressure [bar, gauge]" : "pressure [bar]");
  double zv = 0.0; /* the speed range of the zoom */
  for (int k = 0; k < n; ++k)
    for (size_t i = 0; i < tj[k].tr->rows; ++i) {
      const double *row = pneu_trace_row(tj[k].tr, i);
      if (row[PNEU_COL_X] >= 1e-3 * f.z0 && isfinite(row[PNEU_COL_V])) zv = fmax(zv, row[PNEU_COL_V]);
    }
  f.zv = zv + 0.12 * (zv - f.v_lo) + 1e-3;
  f.xs = malloc(rows * sizeof *f.xs);
  f.ys = malloc(rows * sizeof *f.ys);
  if (!f.xs || !f.ys) {
    st = pneu_error_set(err, PNEU_ENOMEM, "write plot %s: out of memory", path);
  } else {
    st = plot_render(path, &pg, draw_phase, &f, err);
  }
  free(f.xs);
  free(f.ys);
  return st;
}
