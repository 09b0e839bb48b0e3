/*
 * Reading a CSV trace back (pneu_trace_read_csv, include/pneudrive/output.h), for
 * `pneudrive plot RESULT.csv`.
 *
 * A CSV in the engineering set (--units engineering: x_mm, p1_bar, p1_barg with p_atm_bar,
 * T1_degC, G1_l_min_ANR; src/io/engunits.c) is read back to SI column by column.
 * The header's names are mapped to columns with pneu_column_find, so files from a version with
 * more or fewer columns still read: unknown names are skipped, missing columns are NaN. A
 * netlist's extra columns (a chamber's "p<name>_Pa", "T<name>_K", pneu_column_derive) are kept
 * after the standard ones, so that a saved trace plots them again. The
 * rows are finite numbers as written by pneu_trace_write_csv (shortest round-trip digits); "nan" and "inf" are refused
 * with their line, column and column name (a plot of them would be meaningless).
 * The events are not in the CSV; they are recovered from the `stage` column (the controller
 * phase, recorded on the row at each event's time): an A command at the first row, then a
 * command wherever the stage rises to 2, 3 or 4 (B, C, D) and the stop where it reaches 5.
 */
#define _POSIX_C_SOURCE 200809L

#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "io/csvtok.h"
#include "io/engunits.h"
#include "io/textfile.h"
#include "pneudrive/io.h"
#include "pneudrive/output.h"

#define MAX_FIELDS 256

/* Column (1-based, in UTF-8 characters) of the field at f in line. */
static int text_column(const char *line, const char *f) {
  int col = 1;
  for (const char *c = line; c < f; ++c) col += ((unsigned char)*c & 0xC0) != 0x80;
  return col;
}

static void chomp(char *s) {
  size_t n = strlen(s);
  while (n > 0 && (s[n - 1] == '\n' || s[n - 1] == '\r')) s[--n] = '\0';
}

static pneu_status push_event(pneu_trace *tr, double t, int phase, const double *row,
                              const char *path, pneu_error *err) {
  static const char *const what[] = {"", "A: start (from the stage column)",
                                     "B: slow down (from the stage column)",
                                     "C: supply and drain closed (from the stage column)",
                                     "D: brake commanded (from the stage column)",
                                     "carriage at rest, braked (from the stage column)"};
  pneu_event e;
  memset(&e, 0, sizeof e);
  e.t = t;
  e.kind = phase == PNEU_PHASE_STOPPED ? PNEU_EVENT_STOPPED : PNEU_EVENT_COMMAND;
  e.phase = phase;
  e.x = row[PNEU_COL_X];
  e.v = row[PNEU_COL_V];
  snprintf(e.what, sizeof e.what, "%s", what[phase]);
  if (pneu_trace_push_event(tr, &e) != PNEU_OK)
    return pneu_error_set(err, PNEU_ENOMEM, "%s: out of memory", path);
  return PNEU_OK;
}

pneu_status pneu_trace_read_csv(pneu_trace *tr, const char *path, pneu_error *err) {
  return pneu_trace_read_csv_max(tr, path, SIZE_MAX, err);
}

pneu_status pneu_trace_read_csv_max(pneu_trace *tr, const char *path, size_t max_rows,
                                    pneu_error *err) {
  if (!tr || !path) return pneu_error_set(err, PNEU_EINVAL, "read CSV: no trace or no path");
  pneu_trace_clear(tr);
  pneu_text_status ost;
  int e;
  FILE *f = pneu_text_fopen(path, &ost, &e);
  if (!f && ost == PNEU_TEXT_NOTREG)
    return pneu_error_set(err, PNEU_EIO, "%s: cannot read: it is %s, not a regular file", path,
                          pneu_text_kind(e));
  if (!f) return pneu_error_set(err, PNEU_EIO, "%s: cannot open: %s", path, strerror(e));
  char *line = NULL, *field[MAX_FIELDS];
  size_t cap = 0;
  long lineno = 0;
  double conv_scale[MAX_FIELDS], conv_offset[MAX_FIELDS]; /* SI = (v - offset) / scale */
  int conv_gauge[MAX_FIELDS];                                /* + p_atm for a gauge column */
  int map[MAX_FIELDS], nfields = 0, have_stage = 0, last_stage = 0, ncols = PNEU_COL_COUNT;
  pneu_column_info *cl = NULL; /* the trace's columns: the standard ones, then extra ones */
  pneu_status st = PNEU_OK;

  errno = 0;
  ssize_t got0 = getline(&line, &cap, f);
  if (got0 >= 0 && memchr(line, '\0', (size_t)got0)) {
    st = pneu_error_set(err, PNEU_EPARSE, "%s:1: NUL byte in the header; not a text CSV", path);
    goto done;
  }
  if (got0 < 0) {
    st = ferror(f) ? pneu_error_set(err, PNEU_EIO, "%s: read error: %s", path, strerror(errno))
                   : pneu_error_set(err, PNEU_EPARSE, "%s:1: empty file; expected a CSV header "
                                                      "line (time_s,x_m,...)", path);
    goto done;
  }
  lineno = 1;
  chomp(line);
  nfields = pneu_csv_split(line, field, MAX_FIELDS, PNEU_CSV_BLANKS);
  if (nfields > MAX_FIELDS) {
    st = pneu_error_set(err, PNEU_EPARSE, "%s:1: %d columns; at most %d are read", path, nfields,
                        MAX_FIELDS);
    goto done;
  }
  int seen[PNEU_COL_MAX] = {0}, patm_field = -1, any_gauge = 0;
  cl = malloc(PNEU_COL_MAX * sizeof *cl);
  if (!cl) {
    st = pneu_error_set(err, PNEU_ENOMEM, "%s: out of memory", path);
    goto done;
  }
  ncols = PNEU_COL_COUNT;
  for (int c = 0; c < PNEU_COL_COUNT; ++c) cl[c] = *pneu_column_std(c);
  for (int i = 0; i < nfields; ++i) {
    const char *name = field[i];
    char si[PNEU_COLUMN_NAME + 16];
    conv_scale[i] = 1, conv_offset[i] = 0, conv_gauge[i] = 0;
    if (strcmp(name, PNEU_ENG_PATM_COLUMN) == 0) { /* the gauge reference, not a column */
      patm_field = i;
      map[i] = -1;
      continue;
    }
    if (pneu_column_find(name) < 0 &&
        pneu_eng_column_si(name, si, sizeof si, &conv_scale[i], &conv_offset[i], &conv_gauge[i])) {
      name = si; /* an engineering column (--units engineering): read back to SI */
      any_gauge |= conv_gauge[i];
    }
    map[i] = pneu_column_find(name);
    if (map[i] < 0 && ncols < PNEU_COL_MAX && pneu_column_derive(name, &cl[ncols])) {
      map[i] = ncols; /* a netlist's extra column, unless it came before */
      for (int c = PNEU_COL_COUNT; c < ncols; ++c)
        if (strcmp(cl[c].name, name) == 0) map[i] = c;
      if (map[i] == ncols) ++ncols;
    }
    if (map[i] < 0) continue;
    if (seen[map[i]]) {
      st = pneu_error_set(err, PNEU_EPARSE, "%s:1:%d: column \"%s\" appears twice", path,
                          text_column(line, name), name);
      goto done;
    }
    seen[map[i]] = 1;
  }
  if (any_gauge && patm_field < 0) {
    st = pneu_error_set(err, PNEU_EPARSE, "%s:1: gauge pressure columns (_barg) without the "
                        "column " PNEU_ENG_PATM_COLUMN " they are relative to", path);
    goto done;
  }
  if (!seen[PNEU_COL_TIME]) {
    st = pneu_error_set(err, PNEU_EPARSE,
                        "%s:1: no \"time_s\" column; is this a trace written by pneudrive run -o?",
                        path);
    goto done;
  }
  have_stage = seen[PNEU_COL_STAGE];
  st = pneu_trace_set_columns(tr, cl, ncols);
  if (st != PNEU_OK) {
    st = pneu_error_set(err, st, "%s: out of memory", path);
    goto done;
  }

  for (;;) {
    errno = 0;
    ssize_t got = getline(&line, &cap, f);
    if (got < 0) {
      if (ferror(f))
        st = pneu_error_set(err, PNEU_EIO, "%s: read error: %s", path, strerror(errno));
      break;
    }
    ++lineno;
    if (memchr(line, '\0', (size_t)got)) {
      st = pneu_error_set(err, PNEU_EPARSE, "%s:%ld: NUL byte in the line; not a text CSV", path,
                          lineno);
      break;
    }
    chomp(line);
    if (pneu_csv_blank(line, PNEU_CSV_BLANKS)) continue; /* blank line (e.g. at the end) */
    int n = pneu_csv_split(line, field, MAX_FIELDS, PNEU_CSV_BLANKS);
    if (n != nfields) {
      st = pneu_error_set(err, PNEU_EPARSE, "%s:%ld: %d fields, expected %d as in the header",
                          path, lineno, n, nfields);
      break;
    }
    double row[PNEU_COL_MAX], p_atm = 0;
    for (int c = 0; c < ncols; ++c) row[c] = NAN;
    if (patm_field >= 0) {
      if (!pneu_csv_number(field[patm_field], &p_atm) || !(p_atm > 0) || !isfinite(p_atm)) {
        st = pneu_error_set(err, PNEU_EPARSE, "%s:%ld:%d: column " PNEU_ENG_PATM_COLUMN
                            ": \"%.40s\" is not a positive number", path, lineno,
                            text_column(line, field[patm_field]), field[patm_field]);
        goto done;
      }
      p_atm *= 1e5;
    }
    for (int i = 0; i < n; ++i) {
      if (map[i] < 0) continue;
      const char *s = field[i];
      double v;
      if (!pneu_csv_number(s, &v) || !isfinite(v)) {
        st = pneu_error_set(err, PNEU_EPARSE, "%s:%ld:%d: column %s: \"%.40s\" is not %s", path,
                            lineno, text_column(line, s), pneu_trace_column(tr, map[i])->name, s,
                            pneu_csv_number(s, &v) ? "a finite number" : "a number");
        goto done;
      }
      row[map[i]] = (v - conv_offset[i]) / conv_scale[i] + (conv_gauge[i] ? p_atm : 0);
    }
    double t = row[PNEU_COL_TIME];
    if (!isfinite(t) ||
        (tr->rows > 0 && t < pneu_trace_row(tr, tr->rows - 1)[PNEU_COL_TIME])) {
      st = pneu_error_set(err, PNEU_EPARSE, "%s:%ld: time_s = %g %s", path, lineno, t,
                          isfinite(t) ? "is before the previous row's" : "is not finite");
      break;
    }
    if (have_stage && isfinite(row[PNEU_COL_STAGE])) {
      double sv = row[PNEU_COL_STAGE];
      int s = sv >= PNEU_PHASE_ACCEL && sv <= PNEU_PHASE_STOPPED ? (int)sv : 0;
      if (s == 0 || s != sv) {
        st = pneu_error_set(err, PNEU_EPARSE, "%s:%ld: stage = %g is not one of 1 to 5", path,
                            lineno, row[PNEU_COL_STAGE]);
        break;
      }
      if (tr->rows == 0) {
        if ((st = push_event(tr, t, PNEU_PHASE_ACCEL, row, path, err))) break;
        last_stage = PNEU_PHASE_ACCEL;
      }
      /* Only the phase reached is recorded: B -> D without C means C was never issued. */
      if (s > last_stage) {
        if ((st = push_event(tr, t, s, row, path, err))) break;
        last_stage = s;
      }
    }
    if (tr->rows >= max_rows) {
      st = pneu_error_set(err, PNEU_ELIMIT, "%s:%ld: more than %zu data rows", path, lineno,
                          max_rows);
      break;
    }
    if (pneu_trace_push(tr, row) != PNEU_OK) {
      st = pneu_error_set(err, PNEU_ENOMEM, "%s: out of memory at line %ld", path, lineno);
      break;
    }
  }
  if (st == PNEU_OK && tr->rows == 0)
    st = pneu_error_set(err, PNEU_EPARSE, "%s: no data rows after the header", path);
done:
  free(cl);
  free(line);
  fclose(f);
  if (st != PNEU_OK) {
    pneu_trace_clear(tr);
    if (err) { /* fields and the path are quoted in messages: keep them one printable line */
      char shown[PNEU_ERROR_MAX];
      pneu_text_escape(err->message, strlen(err->message), shown, sizeof shown);
      memcpy(err->message, shown, sizeof shown);
    }
  } else {
    pneu_error_clear(err);
  }
  return st;
}
