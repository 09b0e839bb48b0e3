/*
 * Trace -> MATLAB v5 MAT file with matio (pneu_trace_write_mat, include/pneudrive/output.h).
 *
 * Contents (doubles in the unit set chosen, as in the CSV: SI, or engineering, src/io/engunits.c):
 *   <column>  rows×1 double per trace column, named like the CSV header (time_s, p1_Pa, ...;
 *             engineering: x_mm, p1_bar or p1_barg, T1_degC, G1_l_min_ANR)
 *   units     1×1 struct, one char field per column: units.p1_Pa = 'Pa' (units.p1_barg =
 *             'bar gauge')
 *   unit_set  1×1 struct: name ('si' | 'engineering'), pressure ('absolute' | 'gauge'), p_atm
 *             and p_atm_unit (the gauge reference in the set's pressure unit), events (the
 *             units of the events' fields), params (where the parameters' units are)
 *   events    1×n struct array: t [s], kind ('command', 'brake', ...), phase, x [m or mm],
 *             v [m/s], what
 *   params    1×1 struct nested along the parameter key paths, in the set: params.cylinder.bore
 *             = 0.04 (SI; engineering 40), params.valve.supply.law = 'quadratic',
 *             params.valve.nozzle1_area = n×2 [x, y]; engineering pressures that may be typed
 *             gauge (gas.p_supply) in bar gauge with a gauge set, differences in bar
 *   param_units the same struct holding each parameter's unit: param_units.cylinder.bore =
 *             'm' ('mm'), '' for a name, '[mm, m^2]' for a table
 * A MAT v5 file has no attributes on a variable: the units struct (a field per variable, the
 * variable's name carrying the unit too) is what a MATLAB user reads them from.
 * The column vectors are zlib-compressed, the structs are not (see put()). Text is
 * stored as 8-bit characters; non-ASCII bytes are written as '?'.
 *
 * matio writes the file itself, by name: it is given a temporary name next to the target, every
 * matio return is checked, the finished file is walked element by element (mat_complete: matio
 * misses some write errors) and synced, then renamed over the target (src/io/outfile.h). matio's log messages go to
 * a handler that keeps the last one for the error message instead of printing it.
 */
#define _POSIX_C_SOURCE 200809L

#include <matio.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "io/outfile.h"
#include "io/paramtree.h"
#include "pneudrive/io.h"
#include "pneudrive/output.h"
#include "pneudrive/params.h"
#include "pneudrive/trace.h"
#include "pneudrive/version.h"

#define FIELD_MAX 64 /* MATLAB's limit on names is 63 characters */
_Static_assert(PNEU_PARAM_CHILD_MAX <= FIELD_MAX, "parameter struct field names fit MATLAB's limit");

static char mat_last_message[256]; /* matio logs through a process-wide hook; not thread-safe */

static void mat_log(int level, char *message) {
  (void)level;
  snprintf(mat_last_message, sizeof mat_last_message, "%s", message ? message : "");
  for (char *c = mat_last_message; *c; ++c)
    if ((unsigned char)*c < 0x20) *c = ' ';
}

const char *pneu_event_kind_name(int kind) {
  static const char *const names[] = {"command", "brake",   "friction", "stop",
                                       "spool",   "stopped", "valve",    "signal"};
  _Static_assert(sizeof names / sizeof names[0] == PNEU_EVENT_KIND_COUNT,
                 "a name for every event kind (pneudrive/trace.h)");
  return kind >= 0 && kind < (int)(sizeof names / sizeof names[0]) ? names[kind] : "?";
}

/* Not inlined: GCC 12 inlines it with a literal and then warns of an overflow the loop cannot
 * make (-Wstringop-overflow). */
__attribute__((noinline)) static matvar_t *mat_string(const char *name, const char *s) {
  size_t n = strlen(s);
  char *buf = malloc(n + 1);
  if (!buf) return NULL;
  for (size_t i = 0; i < n; ++i) buf[i] = (unsigned char)s[i] < 0x80 ? s[i] : '?';
  buf[n] = '\0';
  size_t dims[2] = {1, n};
  matvar_t *v = Mat_VarCreate(name, MAT_C_CHAR, MAT_T_UINT8, 2, dims, buf, 0);
  free(buf);
  return v;
}

static matvar_t *mat_scalar(const char *name, double x) {
  size_t dims[2] = {1, 1};
  return Mat_VarCreate(name, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, &x, 0);
}

/* Set field of struct s (element i) to v; takes ownership of v. 0 on failure. */
static int set_field(matvar_t *s, const char *field, size_t i, matvar_t *v) {
  if (!v) return 0;
  matvar_t *old = Mat_VarSetStructFieldByName(s, field, i, v);
  Mat_VarFree(old);
  /* matio returns NULL both for "no previous field" and for failure; check it took v. */
  return Mat_VarGetStructFieldByName(s, field, i) == v;
}

/* How the file is written: the unit set, and each column's name and conversion in it. */
typedef struct mat_units {
  int units, gauge;
  double p_atm;                                 /* [Pa] */
  char name[PNEU_COL_MAX][PNEU_COLUMN_NAME + 16]; /* the variables' names */
  pneu_unit_out conv[PNEU_COL_MAX];
} mat_units;

/* A parameter's unit u of SI unit `unit` in the file's set: an absolute pressure (one that may
 * be typed gauge) is gauge in a gauge set, a pressure difference is only scaled. */
static void param_unit(const mat_units *m, const pneu_param_info *in, const char *unit,
                       pneu_unit_out *u) {
  pneu_unit_out_of(unit, m->units, m->gauge && (in->flags & PNEU_PARAM_GAUGE_OK), m->p_atm, u);
}

/* A parameter's value in the set, or (names) its unit's name: "mm", "bar gauge", "" for an
 * enum, "[x unit, y unit]" for a table. */
static matvar_t *mat_param(const pneu_params *p, const pneu_param_info *in, const char *name,
                           const mat_units *m, int names) {
  const void *f = (const char *)p + in->offset;
  pneu_unit_out u, ux;
  param_unit(m, in, in->unit, &u);
  if (in->kind == PNEU_PARAM_REAL)
    return names ? mat_string(name, u.name)
                 : mat_scalar(name, pneu_unit_out_value(&u, *(const double *)f));
  if (in->kind == PNEU_PARAM_ENUM) {
    int e = *(const int *)f, n = 0;
    while (in->enum_names[n]) ++n;
    return mat_string(name, names ? "" : e >= 0 && e < n ? in->enum_names[e] : "?");
  }
  param_unit(m, in, in->x_unit, &ux);
  if (names) {
    char both[96];
    snprintf(both, sizeof both, "[%s, %s]", ux.name, u.name);
    return mat_string(name, both);
  }
  const pneu_table *t = f;
  int n = t->n < 0 ? 0 : t->n > PNEU_TABLE_MAX ? PNEU_TABLE_MAX : t->n;
  double buf[2 * PNEU_TABLE_MAX];
  for (int k = 0; k < n; ++k) {
    buf[k] = pneu_unit_out_value(&ux, t->x[k]); /* column-major: x column, then y column */
    buf[n + k] = pneu_unit_out_value(&u, t->y[k]);
  }
  size_t dims[2] = {(size_t)n, 2};
  return Mat_VarCreate(name, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, buf, 0);
}

/* The struct of every parameter under prefix ("" or "valve.supply."), fields in table order:
 * their values in the set, or (names) their units' names. */
static matvar_t *params_struct(const pneu_params *p, const char *name, const char *prefix,
                               const mat_units *m, int names) {
  size_t nf = 0;
  pneu_param_child *comp = pneu_param_children(prefix, &nf);
  const char **fields = comp ? malloc((nf + 1) * sizeof *fields) : NULL; /* NULL-terminated */
  matvar_t *s = NULL;
  if (!comp || !fields) goto done;
  for (size_t k = 0; k < nf; ++k) fields[k] = comp[k];
  fields[nf] = NULL;
  size_t dims[2] = {1, 1};
  s = Mat_VarCreateStruct2(name, 2, dims, fields);
  for (size_t k = 0; s && k < nf; ++k) {
    char sub[514];
    const pneu_param_info *in = pneu_param_child_info(prefix, comp[k], sub, sizeof sub);
    matvar_t *v = in ? mat_param(p, in, comp[k], m, names)
                     : params_struct(p, comp[k], sub, m, names);
    if (!set_field(s, comp[k], 0, v)) {
      Mat_VarFree(s);
      s = NULL;
    }
  }
done:
  free(comp);
  free(fields);
  return s;
}

static void mat_units_of(const pneu_trace *tr, int units, int gauge, double p_atm, mat_units *m) {
  m->units = units;
  m->gauge = units == PNEU_UNITS_ENGINEERING && gauge;
  m->p_atm = p_atm;
  for (int c = 0; c < pneu_trace_ncols(tr); ++c) {
    const pneu_column_info *ci = pneu_trace_column(tr, c);
    pneu_unit_out_name(ci->name, units, m->gauge, m->name[c], sizeof m->name[c]);
    pneu_unit_out_of(ci->unit, units, m->gauge, p_atm, &m->conv[c]);
  }
}

static matvar_t *units_struct(const pneu_trace *tr, const mat_units *m) {
  const char *fields[PNEU_COL_MAX + 1];
  const int nc = pneu_trace_ncols(tr);
  for (int c = 0; c < nc; ++c) fields[c] = m->name[c];
  fields[nc] = NULL;
  size_t dims[2] = {1, 1};
  matvar_t *s = Mat_VarCreateStruct2("units", 2, dims, fields);
  for (int c = 0; s && c < nc; ++c)
    if (!set_field(s, fields[c], 0, mat_string(fields[c], m->conv[c].name))) {
      Mat_VarFree(s);
      s = NULL;
    }
  return s;
}

static matvar_t *unit_set_struct(const mat_units *m) {
  static const char *const fields[] = {"name",   "pressure", "p_atm", "p_atm_unit",
                                       "events", "params",   NULL};
  pneu_unit_out pa, len;
  pneu_unit_out_of("Pa", m->units, 0, m->p_atm, &pa);
  pneu_unit_out_of("m", m->units, 0, 0, &len);
  char events[96];
  snprintf(events, sizeof events, "t [s], x [%s], v [m/s]", len.name);
  size_t dims[2] = {1, 1};
  matvar_t *s = Mat_VarCreateStruct2("unit_set", 2, dims, fields);
  if (s &&
      (!set_field(s, "name", 0,
                  mat_string("name", m->units == PNEU_UNITS_ENGINEERING ? "engineering" : "si")) ||
       !set_field(s, "pressure", 0, mat_string("pressure", m->gauge ? "gauge" : "absolute")) ||
       !set_field(s, "p_atm", 0, mat_scalar("p_atm", pneu_unit_out_value(&pa, m->p_atm))) ||
       !set_field(s, "p_atm_unit", 0, mat_string("p_atm_unit", pa.name)) ||
       !set_field(s, "events", 0, mat_string("events", events)) ||
       !set_field(s, "params", 0,
                  mat_string("params", m->units == PNEU_UNITS_ENGINEERING
                                           ? "the set's: each one's unit in param_units"
                                           : "SI (m, kg, s, N, K), pressures absolute in Pa; "
                                             "each one's unit in param_units")))) {
    Mat_VarFree(s);
    s = NULL;
  }
  return s;
}

static matvar_t *events_struct(const pneu_trace *tr, const mat_units *m) {
  pneu_unit_out len;
  pneu_unit_out_of("m", m->units, 0, 0, &len);
  static const char *const fields[] = {"t", "kind", "phase", "x", "v", "what", NULL};
  size_t dims[2] = {1, tr->nevents};
  matvar_t *s = Mat_VarCreateStruct2("events", 2, dims, fields);
  for (size_t i = 0; s && i < tr->nevents; ++i) {
    const pneu_event *e = &tr->events[i];
    char what[sizeof e->what + 1];
    memcpy(what, e->what, sizeof e->what);
    what[sizeof e->what] = '\0';
    if (!set_field(s, "t", i, mat_scalar("t", e->t)) ||
        !set_field(s, "kind", i, mat_string("kind", pneu_event_kind_name(e->kind))) ||
        !set_field(s, "phase", i, mat_scalar("phase", e->phase)) ||
        !set_field(s, "x", i, mat_scalar("x", pneu_unit_out_value(&len, e->x))) ||
        !set_field(s, "v", i, mat_scalar("v", e->v)) ||
        !set_field(s, "what", i, mat_string("what", what))) {
      Mat_VarFree(s);
      s = NULL;
    }
  }
  return s;
}

/*
 * matio does not report every failed write (stdio buffers; a full disk gave a truncated file and
 * a successful Mat_Close), so the finished file is walked: a 128-byte header, then exactly
 * `nvars` top-level elements (8-byte tag: type, byte count, then the data) that end exactly at
 * the end of the file. 1 if complete.
 */
static uint32_t bswap32(uint32_t x) {
  return (x >> 24) | ((x >> 8) & 0xff00u) | ((x << 8) & 0xff0000u) | (x << 24);
}

static int mat_complete(const char *path, int nvars) {
  FILE *f = fopen(path, "rb");
  if (!f) return 0;
  unsigned char head[128];
  int ok = fread(head, 1, sizeof head, f) == sizeof head && fseek(f, 0, SEEK_END) == 0;
  const long size = ok ? ftell(f) : -1;
  const int swap = head[126] == 'M' && head[127] == 'I'; /* written on the other endianness */
  long at = 128;
  int count = 0;
  while (ok && at < size) {
    unsigned char b[8];
    ok = fseek(f, at, SEEK_SET) == 0 && fread(b, 1, 8, f) == 8;
    if (!ok) break;
    uint32_t type, nbytes;
    memcpy(&type, b, 4);
    memcpy(&nbytes, b + 4, 4);
    if (swap) {
      type = bswap32(type);
      nbytes = bswap32(nbytes);
    }
    /* miCOMPRESSED data are not padded, miMATRIX data to 8 bytes (offsets need not be aligned) */
    const long next = at + 8 + (type == 15 ? (long)nbytes : ((long)nbytes + 7) / 8 * 8);
    ok = (type == 14 || type == 15) && next <= size;
    at = next;
    ++count;
  }
  fclose(f);
  return ok && at == size && count == nvars;
}

/* Write and free v; 0 on success. Numeric arrays are zlib-compressed; structs are not: matio
 * 1.5.12 to 1.5.27 write compressed structs that other readers (and matio itself) misread
 * (tbeu/matio issue 251), and they are small. */
static int put(mat_t *mat, matvar_t *v) {
  if (!v) return -1;
  enum matio_compression z =
      v->class_type == MAT_C_STRUCT ? MAT_COMPRESSION_NONE : MAT_COMPRESSION_ZLIB;
  int rc = Mat_VarWrite(mat, v, z);
  Mat_VarFree(v);
  return rc;
}

pneu_status pneu_trace_write_mat(const pneu_trace *tr, const pneu_params *p, const char *path,
                                 pneu_error *err) {
  return pneu_trace_write_mat_units(tr, p, path, PNEU_UNITS_SI, 0, 0, err);
}

pneu_status pneu_trace_write_mat_units(const pneu_trace *tr, const pneu_params *p,
                                       const char *path, int units, int gauge, double p_atm,
                                       pneu_error *err) {
  if (!tr || !path || !*path)
    return pneu_error_set(err, PNEU_EINVAL, "write MAT file: no trace or no output path");
  if (tr->rows > 0 && !tr->data)
    return pneu_error_set(err, PNEU_EINVAL, "write MAT file %s: trace has rows but no data", path);
  if (units != PNEU_UNITS_SI && units != PNEU_UNITS_ENGINEERING)
    return pneu_error_set(err, PNEU_EINVAL, "write MAT file %s: unknown unit set %d", path, units);
  mat_units mu; /* about 17 kB */
  mat_units_of(tr, units, gauge, p_atm, &mu);
  pneu_tmpfile t;
  pneu_status st = pneu_tmp_create(&t, path, "MAT file", NULL, err);
  if (st != PNEU_OK) return st;

  mat_last_message[0] = '\0';
  Mat_LogInitFunc("pneudrive", mat_log);
  const char *what = "create";
  mat_t *mat = Mat_CreateVer(
      t.tmp, "MATLAB 5.0 MAT-file, written by pneudrive " PNEUDRIVE_VERSION_STRING, MAT_FT_MAT5);
  double *col = NULL;
  if (!mat) goto fail;
  what = "write";
  col = malloc((tr->rows ? tr->rows : 1) * sizeof *col);
  if (!col) {
    st = pneu_error_set(err, PNEU_ENOMEM, "write MAT file %s: out of memory", path);
    goto cleanup;
  }
  for (int c = 0; c < pneu_trace_ncols(tr); ++c) { /* the trace's columns: the netlist's */
    for (size_t r = 0; r < tr->rows; ++r)
      col[r] = units == PNEU_UNITS_SI ? pneu_trace_row(tr, r)[c]
                                      : pneu_unit_out_value(&mu.conv[c], pneu_trace_row(tr, r)[c]);
    size_t dims[2] = {tr->rows, 1};
    if (put(mat, Mat_VarCreate(mu.name[c], MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, col,
                               MAT_F_DONT_COPY_DATA)) != 0)
      goto fail;
  }
  if (put(mat, units_struct(tr, &mu)) != 0 || put(mat, unit_set_struct(&mu)) != 0 ||
      put(mat, events_struct(tr, &mu)) != 0)
    goto fail;
  if (p && (put(mat, params_struct(p, "params", "", &mu, 0)) != 0 ||
            put(mat, params_struct(p, "param_units", "", &mu, 1)) != 0))
    goto fail;
  free(col);
  col = NULL;
  what = "close";
  {
    int rc = Mat_Close(mat);
    mat = NULL;
    if (rc != 0) goto fail;
  }
  if (!mat_complete(t.tmp, pneu_trace_ncols(tr) + 3 + 2 * (p != NULL))) {
    st = pneu_error_set(err, PNEU_EIO,
                        "cannot write MAT file %s: the file matio wrote is incomplete (disk full?)",
                        path);
    goto cleanup;
  }
  st = pneu_tmp_commit(&t, "MAT file", err);
  if (st == PNEU_OK) pneu_error_clear(err);
  return st;

fail:
  st = pneu_error_set(err, PNEU_EIO, "cannot %s MAT file %s%s%s", what, path,
                      mat_last_message[0] ? ": " : "", mat_last_message);
cleanup:
  free(col);
  if (mat) Mat_Close(mat);
  pneu_tmp_abort(&t);
  return st;
}
