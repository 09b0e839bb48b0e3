/* Reading identification inputs (fit.h): free-parameter specs, target files, measured traces.
 * The fitting layer, above io: the JSON, CSV and text readers of src/io/ do the scanning. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <jansson.h>

#include "io/csvtok.h"
#include "io/jsonpos.h"
#include "io/textfile.h"
#include "fit/space.h"
#include "pneudrive/fit.h"
#include "pneudrive/io.h"

/* The whole file; NULL (and the message set) if it cannot be opened or read. */
static char *slurp(const char *path, size_t *len, pneu_error *err) {
  char *text;
  int e;
  switch (pneu_text_read(path, (size_t)1 << 30, &text, len, &e)) {
    case PNEU_TEXT_OK: return text;
    case PNEU_TEXT_OPEN:
      pneu_error_set(err, PNEU_EIO, "%s: cannot open: %s", path, strerror(e));
      break;
    case PNEU_TEXT_NOTREG:
      pneu_error_set(err, PNEU_EIO, "%s: cannot read: it is %s, not a regular file", path,
                     pneu_text_kind(e));
      break;
    default: pneu_error_set(err, PNEU_EIO, "%s: cannot read", path); break;
  }
  return NULL;
}

/* Number or "<number> <unit>" into SI `unit`. */
static pneu_status value_of(const char *what, const json_t *v, const char *unit, double *out,
                            pneu_error *err) {
  if (json_is_number(v)) {
    *out = json_number_value(v);
    if (isfinite(*out)) return PNEU_OK;
  } else if (json_is_string(v)) {
    pneu_error ue;
    pneu_status st = pneu_units_convert(json_string_value(v), unit, 0, 101325.0, out, &ue);
    if (st != PNEU_OK) return pneu_error_set(err, st, "%s: %s", what, ue.message);
    return PNEU_OK;
  }
  return pneu_error_set(err, PNEU_ETYPE, "%s: expected a number or a \"<number> <unit>\" string",
                        what);
}

/* SI unit of a feature from its name's suffix. */
static const char *feature_unit(const char *name) {
  static const struct { const char *suffix, *unit; } map[] = {
      {"_m_s", "m/s"}, {"_Pa", "Pa"}, {"_s", "s"}, {"_m", "m"}};
  size_t n = strlen(name);
  for (size_t i = 0; i < sizeof map / sizeof map[0]; ++i) {
    size_t k = strlen(map[i].suffix);
    if (n > k && strcmp(name + n - k, map[i].suffix) == 0) return map[i].unit;
  }
  return "1";
}

pneu_status pneu_fit_load_targets(const char *path, pneu_fit_target *tg, int max, int *count,
                                  pneu_error *err) {
  size_t len;
  *count = 0;
  char *text = slurp(path, &len, err);
  if (!text) return PNEU_EIO;
  size_t big_at = 0; /* jansson's memory grows with the values: bound them first */
  pneu_json_excess big = pneu_json_bound(text, len, 32, 100000, &big_at);
  if (big != PNEU_JSON_FITS) {
    int bl, bc;
    pneu_json_linecol(text, len, big_at, &bl, &bc);
    pneu_status bst = pneu_error_set(err, PNEU_ELIMIT, "%s:%d:%d: %s; not a targets file", path,
                                     bl, bc,
                                     big == PNEU_JSON_TOO_DEEP ? "nested deeper than 32 levels"
                                                               : "more than 100000 values");
    free(text);
    return bst;
  }
  json_error_t je;
  json_t *root = json_loadb(text, len, JSON_REJECT_DUPLICATES, &je);
  pneu_status st = PNEU_OK;
  char where[64];
  int line = 0, col = 0;
#define LOCATED(code, at, ...)                                                          \
  do {                                                                                  \
    pneu_error e2;                                                                      \
    pneu_error_set(&e2, code, __VA_ARGS__);                                             \
    if (pneu_json_locate(text, len, at, &line, &col))                                   \
      st = pneu_error_set(err, code, "%s:%d:%d: %s", path, line, col, e2.message);      \
    else                                                                                \
      st = pneu_error_set(err, code, "%s: %s", path, e2.message);                       \
    goto out;                                                                           \
  } while (0)
  if (!root) {
    st = pneu_error_set(err, PNEU_EPARSE, "%s:%d:%d: invalid JSON: %s", path, je.line, je.column,
                        je.text);
    goto out;
  }
  json_t *arr = json_object_get(root, "targets");
  if (!json_is_array(arr) || json_array_size(arr) == 0)
    LOCATED(PNEU_EPARSE, "targets", "expected {\"targets\": [{\"feature\", \"value\", \"tol\"}, ...]}");
  if ((int)json_array_size(arr) > max)
    LOCATED(PNEU_ELIMIT, "targets", "%zu targets, at most %d", json_array_size(arr), max);
  for (size_t i = 0; i < json_array_size(arr); ++i) {
    json_t *t = json_array_get(arr, i);
    snprintf(where, sizeof where, "targets[%zu]", i);
    if (!json_is_object(t)) LOCATED(PNEU_ETYPE, where, "%s: expected an object", where);
    const char *k;
    json_t *v;
    json_object_foreach(t, k, v) {
      if (strcmp(k, "feature") && strcmp(k, "value") && strcmp(k, "tol") && k[0] != '_') {
        char at[96];
        snprintf(at, sizeof at, "%s.%s", where, k);
        LOCATED(PNEU_EKEY, at, "%s: unknown key (feature, value, tol)", at);
      }
    }
    json_t *f = json_object_get(t, "feature");
    if (!json_is_string(f) || strlen(json_string_value(f)) >= sizeof tg->feature)
      LOCATED(PNEU_ETYPE, where, "%s.feature: expected a feature name", where);
    pneu_fit_target *o = &tg[i];
    snprintf(o->feature, sizeof o->feature, "%s", json_string_value(f));
    double dummy;
    int present;
    if (pneu_fit_feature(o->feature, NULL, NULL, &dummy, &present) == PNEU_EKEY) {
      char at[96];
      snprintf(at, sizeof at, "%s.feature", where);
      LOCATED(PNEU_EKEY, at, "%s: unknown feature \"%s\"", at, o->feature);
    }
    const char *unit = feature_unit(o->feature);
    char at[96], what[128];
    snprintf(at, sizeof at, "%s.value", where);
    snprintf(what, sizeof what, "%s (%s)", at, unit);
    pneu_error e3;
    if (!json_object_get(t, "value")) LOCATED(PNEU_EKEY, where, "%s: missing \"value\"", where);
    if (value_of(what, json_object_get(t, "value"), unit, &o->value, &e3))
      LOCATED(PNEU_ERANGE, at, "%s", e3.message);
    snprintf(at, sizeof at, "%s.tol", where);
    snprintf(what, sizeof what, "%s (%s)", at, unit);
    if (!json_object_get(t, "tol")) LOCATED(PNEU_EKEY, where, "%s: missing \"tol\"", where);
    if (value_of(what, json_object_get(t, "tol"), unit, &o->tol, &e3))
      LOCATED(PNEU_ERANGE, at, "%s", e3.message);
    if (!(o->tol > 0)) LOCATED(PNEU_ERANGE, at, "%s: %g must be > 0 %s", at, o->tol, unit);
  }
  *count = (int)json_array_size(arr);
#undef LOCATED
out:
  json_decref(root);
  free(text);
  return st;
}

pneu_status pneu_fit_parse_free(const char *text, pneu_fit_free *out, pneu_error *err) {
  return pneu_fit_parse_free_in(NULL, text, out, err);
}

pneu_status pneu_fit_parse_free_in(const pneu_params *p, const char *text, pneu_fit_free *out,
                                   pneu_error *err) {
  char buf[256];
  if (strlen(text) >= sizeof buf)
    return pneu_error_set(err, PNEU_EINVAL, "%s: too long", text);
  strcpy(buf, text);
  char *a = strchr(buf, ':'), *b = a ? strchr(a + 1, ':') : NULL;
  if (!a || !b || strchr(b + 1, ':'))
    return pneu_error_set(err, PNEU_EINVAL, "%s: expected KEY:LO:HI", text);
  *a = *b = '\0';
  pneu_param_info in;
  if (!pneu_param_lookup(p, buf, &in) || in.kind != PNEU_PARAM_REAL)
    return pneu_error_set(err, PNEU_EKEY, "%s: unknown or not a real parameter", buf);
  memset(out, 0, sizeof *out);
  snprintf(out->key, sizeof out->key, "%.95s", buf);
  snprintf(out->unit, sizeof out->unit, "%s", in.unit);
  pneu_error e2;
  /* as p's file reads them: gauge marks, and sim.pressure_reference for unmarked pressures */
  if (pneu_space_value(p, &in, a + 1, 1, &out->lo, &e2) ||
      pneu_space_value(p, &in, b + 1, 1, &out->hi, &e2))
    return pneu_error_set(err, PNEU_EUNIT, "%s: %s", buf, e2.message);
  return pneu_space_check_bounds(&in, buf, out->lo, out->hi, err);
}

void pneu_fit_data_free(pneu_fit_data *d) {
  free(d->t);
  free(d->v);
  memset(d, 0, sizeof *d);
}

/* The next line of the text at *save, cut at its '\n', and counted; NULL at the end. */
static char *next_line(char **save, int *lineno) {
  char *line = *save;
  if (!line || !*line) return NULL;
  char *nl = strchr(line, '\n');
  *save = nl ? nl + 1 : NULL;
  if (nl) *nl = '\0';
  ++*lineno;
  return line;
}

pneu_status pneu_fit_load_trace(const char *path, const char *columns, pneu_fit_data *d,
                                pneu_error *err) {
  enum { MAXF = 128 };
  memset(d, 0, sizeof *d);
  size_t len;
  char *text = slurp(path, &len, err);
  if (!text) return PNEU_EIO;
  pneu_status st = PNEU_OK;
  char *fields[MAXF];
  int header_n = 0, lineno = 0, tcol = -1, src[PNEU_COL_COUNT];
  char *save = text, *line;
  size_t cap = 0;
  /* header */
  while ((line = next_line(&save, &lineno)) != NULL) {
    if (line[0] == '#' || pneu_csv_blank(line, " \t\r")) continue;
    line[strcspn(line, "\r")] = '\0';
    header_n = pneu_csv_split(line, fields, MAXF, NULL);
    break;
  }
  if (header_n == 0) {
    st = pneu_error_set(err, PNEU_EPARSE, "%s: empty file; expected a CSV header (time_s,...)", path);
    goto fail;
  }
  if (header_n > MAXF) {
    st = pneu_error_set(err, PNEU_ELIMIT, "%s:%d: %d columns, at most %d", path, lineno, header_n, MAXF);
    goto fail;
  }
  int hidx[MAXF];
  for (int i = 0; i < header_n; ++i) {
    hidx[i] = pneu_column_find(fields[i]);
    if (hidx[i] == PNEU_COL_TIME) tcol = i;
    for (int j = 0; j < i && hidx[i] >= 0; ++j) {
      if (hidx[j] != hidx[i]) continue;
      st = pneu_error_set(err, PNEU_EPARSE, "%s:%d:%d: column \"%s\" appears twice (first at %d)",
                          path, lineno, (int)(fields[i] - line) + 1, fields[i],
                          (int)(fields[j] - line) + 1);
      goto fail;
    }
  }
  if (tcol < 0) {
    st = pneu_error_set(err, PNEU_EPARSE, "%s:%d: no time_s column in the header", path, lineno);
    goto fail;
  }
  if (columns && *columns) {
    char cbuf[1024];
    snprintf(cbuf, sizeof cbuf, "%s", columns);
    char *names[PNEU_COL_COUNT + 1];
    int nn = pneu_csv_split(cbuf, names, PNEU_COL_COUNT + 1, NULL);
    if (nn > PNEU_COL_COUNT) {
      st = pneu_error_set(err, PNEU_ELIMIT, "--columns: too many columns");
      goto fail;
    }
    for (int k = 0; k < nn; ++k) {
      int c = pneu_column_find(names[k]);
      if (c < 0) {
        st = pneu_error_set(err, PNEU_EKEY, "--columns: unknown column \"%s\"", names[k]);
        goto fail;
      }
      if (c == PNEU_COL_TIME) continue;
      int found = -1;
      for (int i = 0; i < header_n; ++i)
        if (hidx[i] == c) found = i;
      if (found < 0) {
        st = pneu_error_set(err, PNEU_EKEY, "%s:%d: column \"%s\" is missing from the header", path,
                            lineno, names[k]);
        goto fail;
      }
      d->col[d->ncols] = c;
      src[d->ncols++] = found;
    }
  } else {
    for (int i = 0; i < header_n; ++i)
      if (hidx[i] >= 0 && hidx[i] != PNEU_COL_TIME && hidx[i] != PNEU_COL_STAGE &&
          hidx[i] != PNEU_COL_MODE && d->ncols < PNEU_COL_COUNT) {
        d->col[d->ncols] = hidx[i];
        src[d->ncols++] = i;
      }
  }
  if (d->ncols == 0) {
    st = pneu_error_set(err, PNEU_EKEY, "%s:%d: no column to fit", path, lineno);
    goto fail;
  }
  /* rows */
  while ((line = next_line(&save, &lineno)) != NULL) {
    line[strcspn(line, "\r")] = '\0';
    if (line[0] == '#' || pneu_csv_blank(line, PNEU_CSV_BLANKS)) continue;
    int nf = pneu_csv_split(line, fields, MAXF, NULL);
    if (nf != header_n) {
      st = pneu_error_set(err, PNEU_EPARSE, "%s:%d: %d fields, the header has %d", path, lineno, nf,
                          header_n);
      goto fail;
    }
    if (d->n == cap) {
      cap = cap ? 2 * cap : 256;
      double *nt = realloc(d->t, cap * sizeof *nt);
      if (nt) d->t = nt;
      double *nv = realloc(d->v, cap * (size_t)d->ncols * sizeof *nv);
      if (nv) d->v = nv;
      if (!nt || !nv) {
        st = pneu_error_set(err, PNEU_ENOMEM, "%s: out of memory", path);
        goto fail;
      }
    }
    for (int k = -1; k < d->ncols; ++k) {
      int i = k < 0 ? tcol : src[k];
      double v;
      if (!pneu_csv_number(fields[i], &v) || !isfinite(v)) {
        st = pneu_error_set(err, PNEU_EPARSE, "%s:%d:%d: %s: \"%s\" is not a finite number", path,
                            lineno, (int)(fields[i] - line) + 1,
                            pneu_column_name(k < 0 ? PNEU_COL_TIME : d->col[k]), fields[i]);
        goto fail;
      }
      if (k < 0) {
        if (d->n > 0 && !(v > d->t[d->n - 1])) {
          st = pneu_error_set(err, PNEU_ECONSIST, "%s:%d:%d: time_s %g is not after the previous %g",
                              path, lineno, (int)(fields[i] - line) + 1, v, d->t[d->n - 1]);
          goto fail;
        }
        d->t[d->n] = v;
      } else {
        d->v[d->n * (size_t)d->ncols + (size_t)k] = v;
      }
    }
    ++d->n;
  }
  if (d->n < 2) {
    st = pneu_error_set(err, PNEU_EPARSE, "%s: %zu data rows, need at least 2", path, d->n);
    goto fail;
  }
  for (int k = 0; k < d->ncols; ++k) {
    double lo = INFINITY, hi = -INFINITY;
    for (size_t i = 0; i < d->n; ++i) {
      double v = d->v[i * (size_t)d->ncols + (size_t)k];
      lo = fmin(lo, v);
      hi = fmax(hi, v);
    }
    d->scale[k] = hi > lo ? hi - lo : fmax(fabs(hi), 1.0);
  }
  free(text);
  return PNEU_OK;
fail:
  free(text);
  pneu_fit_data_free(d);
  return st;
}
