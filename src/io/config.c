/*
 * JSON parameter files and --set overrides (include/pneudrive/io.h), driven by the parameter
 * table (src/circuit/params.c).
 *
 * File format: one JSON object nested along the table's dotted keys,
 *   {"cylinder": {"bore": "40 mm", "stroke": 0.4}, "control": {"level": "program"},
 *    "valve": {"nozzle1_area": [[0, 3.1e-6], [0.306, 3.1e-6], [0.31, 3.1e-8]]}}
 *   - a real is a JSON number (SI) or a string "<number> <unit>" (pneu_units_convert); absolute
 *     pressures also take "<number> <unit> gauge" (adds gas.p_atm; a gas.p_atm given in the same
 *     file is applied first);
 *   - an enum is one of its names, as a string;
 *   - a table is [[x, y], ...]: 1 to PNEU_TABLE_MAX pairs, x [m] strictly increasing, y in the
 *     entry's unit (numbers in SI, or unit strings like the reals);
 *   - comments: any key starting with "_" (any value, at any level), "$comment" (a string, at
 *     any level) and a top-level "description" (a string) are ignored.
 * Everything else is an error: unknown keys (also dotted keys like "cylinder.bore" at the top
 * level: nest objects instead), duplicate keys, wrong JSON types, non-finite or out-of-range
 * values, unknown or wrong-dimension units, unknown enum names, malformed tables, an empty file,
 * a byte order mark, a top level that is not an object, nesting deeper than jansson's limit.
 *
 * Messages are one line, "FILE:LINE:COL: KEY: what is wrong". jansson keeps no positions of a
 * parsed document, so a small scanner over the raw text (strings, escapes, nesting) finds the
 * line and column of a key path such as "cylinder.bore" or of a table point "valve.x[2]".
 * Columns count characters (UTF-8 code points) from 1, as jansson's do.
 *
 * Loading is all-or-nothing: p is only changed when the whole file loaded and validated.
 */
#define _POSIX_C_SOURCE 200809L

#include <errno.h>
#include <jansson.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "pneudrive/io.h"
#include "io/jsonpos.h"
#include "io/textfile.h"

#define PATH_CAP 512          /* longest key path kept by the scanner and in messages */
#define SCAN_DEPTH 64         /* deeper values are skipped by the scanner, not descended */
#define FILE_MAX (64u << 20)  /* a parameter file larger than this is refused */

/* ------------------------------------------------------------------------------------------ */
/* Position locator over the raw JSON text                                                     */

typedef struct scanner {
  const char *t;
  size_t n, i;
  int done;
  char path[PATH_CAP];
  /* mode 1: find the first key/element whose path is `target` */
  const char *target;
  int found;
  size_t found_off;
  /* mode 2: the last key/element starting before `before` (and its path) */
  size_t before;
  char last_path[PATH_CAP];
  size_t last_off;
  int have_last;
} scanner;

static int sc_is_ws(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; }

static void sc_ws(scanner *s) {
  while (s->i < s->n && sc_is_ws(s->t[s->i])) s->i++;
}

static void sc_put(char *out, size_t cap, size_t *len, char c) {
  if (out && *len + 1 < cap) out[*len] = c;
  (*len)++;
}

static void sc_put_utf8(char *out, size_t cap, size_t *len, unsigned long cp) {
  if (cp < 0x80) {
    sc_put(out, cap, len, (char)cp);
  } else if (cp < 0x800) {
    sc_put(out, cap, len, (char)(0xC0 | (cp >> 6)));
    sc_put(out, cap, len, (char)(0x80 | (cp & 0x3F)));
  } else if (cp < 0x10000) {
    sc_put(out, cap, len, (char)(0xE0 | (cp >> 12)));
    sc_put(out, cap, len, (char)(0x80 | ((cp >> 6) & 0x3F)));
    sc_put(out, cap, len, (char)(0x80 | (cp & 0x3F)));
  } else {
    sc_put(out, cap, len, (char)(0xF0 | (cp >> 18)));
    sc_put(out, cap, len, (char)(0x80 | ((cp >> 12) & 0x3F)));
    sc_put(out, cap, len, (char)(0x80 | ((cp >> 6) & 0x3F)));
    sc_put(out, cap, len, (char)(0x80 | (cp & 0x3F)));
  }
}

static int sc_hex4(scanner *s, unsigned long *v) {
  if (s->n - s->i < 4) return 0;
  *v = 0;
  for (int k = 0; k < 4; ++k) {
    char c = s->t[s->i++];
    int d = c >= '0' && c <= '9' ? c - '0' : c >= 'a' && c <= 'f' ? c - 'a' + 10
            : c >= 'A' && c <= 'F' ? c - 'A' + 10 : -1;
    if (d < 0) return 0;
    *v = *v * 16 + (unsigned long)d;
  }
  return 1;
}

/* A string at s->i (its opening quote), decoded into out (NUL-terminated, may be truncated;
 * *len is the full decoded length). 0 if malformed or unterminated. */
static int sc_string(scanner *s, char *out, size_t cap, size_t *len) {
  size_t l = 0;
  s->i++;
  for (;;) {
    if (s->i >= s->n) return 0;
    char c = s->t[s->i++];
    if (c == '"') break;
    if (c != '\\') {
      sc_put(out, cap, &l, c);
      continue;
    }
    if (s->i >= s->n) return 0;
    char e = s->t[s->i++];
    switch (e) {
      case 'b': sc_put(out, cap, &l, '\b'); break;
      case 'f': sc_put(out, cap, &l, '\f'); break;
      case 'n': sc_put(out, cap, &l, '\n'); break;
      case 'r': sc_put(out, cap, &l, '\r'); break;
      case 't': sc_put(out, cap, &l, '\t'); break;
      case 'u': {
        unsigned long cp, lo;
        if (!sc_hex4(s, &cp)) return 0;
        if (cp >= 0xD800 && cp < 0xDC00 && s->n - s->i >= 6 && s->t[s->i] == '\\' &&
            s->t[s->i + 1] == 'u') {
          size_t save = s->i;
          s->i += 2;
          if (sc_hex4(s, &lo) && lo >= 0xDC00 && lo < 0xE000)
            cp = 0x10000 + ((cp - 0xD800) << 10) + (lo - 0xDC00);
          else
            s->i = save;
        }
        sc_put_utf8(out, cap, &l, cp);
        break;
      }
      default: sc_put(out, cap, &l, e); break; /* \" \\ \/ */
    }
  }
  if (out && cap) out[l < cap ? l : cap - 1] = '\0';
  if (len) *len = l;
  return 1;
}

/* Skip one value without descending (deep values). */
static void sc_skip(scanner *s) {
  size_t depth = 0;
  while (s->i < s->n) {
    char c = s->t[s->i];
    if (c == '"') {
      if (!sc_string(s, NULL, 0, NULL)) {
        s->done = 1;
        return;
      }
    } else if (c == '{' || c == '[') {
      depth++;
      s->i++;
    } else if (c == '}' || c == ']') {
      if (depth == 0) return;
      depth--;
      s->i++;
    } else if (c == ',' && depth == 0) {
      return;
    } else {
      s->i++;
    }
    if (depth == 0 && (c == '}' || c == ']' || c == '"')) return;
  }
}

static void sc_visit(scanner *s, size_t off) {
  if (s->target) {
    if (!s->found && strcmp(s->path, s->target) == 0) {
      s->found = 1;
      s->found_off = off;
      s->done = 1;
    }
  } else if (off < s->before) {
    memcpy(s->last_path, s->path, sizeof s->path);
    s->last_off = off;
    s->have_last = 1;
  } else {
    s->done = 1;
  }
}

/* Extend the path at plen with ".key", "key" or "[idx]"; returns the new length. A component
 * that does not fit makes the path unmatchable. */
static size_t sc_extend(scanner *s, size_t plen, const char *key, size_t klen, long idx) {
  char comp[64];
  const char *add;
  size_t alen;
  if (key) {
    add = key;
    alen = klen;
  } else {
    snprintf(comp, sizeof comp, "[%ld]", idx);
    add = comp;
    alen = strlen(comp);
  }
  size_t dot = (key && plen > 0) ? 1 : 0;
  if (plen + dot + alen + 1 > sizeof s->path || strlen(add) != alen) {
    if (plen + 2 <= sizeof s->path) {
      s->path[plen] = '\x01';
      s->path[plen + 1] = '\0';
      return plen + 1;
    }
    return plen;
  }
  if (dot) s->path[plen] = '.';
  memcpy(s->path + plen + dot, add, alen);
  s->path[plen + dot + alen] = '\0';
  return plen + dot + alen;
}

/* At an object's or array's opening bracket: step over it; 1 if the container is empty (its
 * closing bracket `close` is stepped over too). */
static int sc_open(scanner *s, char close) {
  s->i++;
  sc_ws(s);
  if (s->i < s->n && s->t[s->i] == close) {
    s->i++;
    return 1;
  }
  return 0;
}

/* After a member's value (path restored to plen): 1 at a comma, stepped over, another member
 * follows; 0 at the closing bracket `close` (stepped over), or when the scan is done. */
static int sc_next(scanner *s, size_t plen, char close) {
  s->path[plen] = '\0';
  if (s->done) return 0;
  sc_ws(s);
  if (s->i < s->n && s->t[s->i] == ',') {
    s->i++;
    return 1;
  }
  if (s->i < s->n && s->t[s->i] == close)
    s->i++;
  else
    s->done = 1;
  return 0;
}

static void sc_value(scanner *s, size_t plen, int depth) {
  sc_ws(s);
  if (s->done || s->i >= s->n) {
    s->done = 1;
    return;
  }
  char c = s->t[s->i];
  if (depth >= SCAN_DEPTH && (c == '{' || c == '[')) {
    sc_skip(s);
    return;
  }
  if (c == '{') {
    if (sc_open(s, '}')) return;
    do {
      sc_ws(s);
      if (s->i >= s->n || s->t[s->i] != '"') {
        s->done = 1;
        return;
      }
      size_t koff = s->i, klen;
      char key[PATH_CAP];
      if (!sc_string(s, key, sizeof key, &klen)) {
        s->done = 1;
        return;
      }
      size_t nl = sc_extend(s, plen, key, klen < sizeof key ? klen : sizeof key, 0);
      if (klen >= sizeof key) nl = sc_extend(s, plen, "\x01", 1, 0);
      sc_visit(s, koff);
      if (s->done) return;
      sc_ws(s);
      if (s->i >= s->n || s->t[s->i] != ':') {
        s->done = 1;
        return;
      }
      s->i++;
      sc_value(s, nl, depth + 1);
    } while (sc_next(s, plen, '}'));
    return;
  }
  if (c == '[') {
    if (sc_open(s, ']')) return;
    long idx = 0;
    do {
      sc_ws(s);
      size_t nl = sc_extend(s, plen, NULL, 0, idx++);
      sc_visit(s, s->i);
      if (s->done) return;
      sc_value(s, nl, depth + 1);
    } while (sc_next(s, plen, ']'));
    return;
  }
  if (c == '"') {
    if (!sc_string(s, NULL, 0, NULL)) s->done = 1;
    return;
  }
  size_t start = s->i;
  while (s->i < s->n && !sc_is_ws(s->t[s->i]) && s->t[s->i] != ',' && s->t[s->i] != ']' &&
         s->t[s->i] != '}')
    s->i++;
  if (s->i == start) s->done = 1;
}

static void sc_init(scanner *s, const char *t, size_t n) {
  memset(s, 0, sizeof *s);
  s->t = t;
  s->n = n;
}

/* Line and column (1-based, columns in code points) of byte offset off. */
static void text_linecol(const char *t, size_t n, size_t off, int *line, int *col) {
  int l = 1, c = 1;
  if (off > n) off = n;
  for (size_t i = 0; i < off; ++i) {
    unsigned char b = (unsigned char)t[i];
    if (b == '\n') {
      l++;
      c = 1;
    } else if ((b & 0xC0) != 0x80) {
      c++;
    }
  }
  *line = l;
  *col = c;
}

/* Offset of the key (or array element) at key path `path`; 1 if found. */
static int text_find(const char *t, size_t n, const char *path, size_t *off) {
  if (!t) return 0;
  scanner s;
  sc_init(&s, t, n);
  s.target = path;
  sc_value(&s, 0, 0);
  if (s.found) *off = s.found_off;
  return s.found;
}

/* ------------------------------------------------------------------------------------------ */
/* Messages                                                                                    */

typedef struct loader {
  const char *name; /* file name, or NULL for --set */
  const char *text; /* raw text for locating, or NULL */
  size_t len;
  pneu_params *p;   /* the parameters being changed (a copy while loading a file) */
  pneu_error *err;
} loader;

static void one_line(pneu_error *err) {
  if (!err) return;
  for (char *c = err->message; *c; ++c)
    if ((unsigned char)*c < 0x20 || *c == 0x7f) *c = ' ';
}

/* "NAME:LINE:COL: KEY: body" (line <= 0: "NAME: KEY: body"), or "--set KEY: body". */
static pneu_status emit(const loader *ld, pneu_status code, int line, int col, const char *key,
                        const char *body) {
  if (!ld->name)
    pneu_error_set(ld->err, code, "--set %s: %s", key ? key : "", body);
  else if (line > 0)
    pneu_error_set(ld->err, code, "%s:%d:%d: %s%s%s", ld->name, line, col, key ? key : "",
                   key ? ": " : "", body);
  else
    pneu_error_set(ld->err, code, "%s: %s%s%s", ld->name, key ? key : "", key ? ": " : "", body);
  one_line(ld->err);
  return code;
}

/* Locate path (or its nearest located parent) in the loader's text. */
static int locate(const loader *ld, const char *path, int *line, int *col) {
  char buf[PATH_CAP];
  if (!ld->text || !path) return 0;
  snprintf(buf, sizeof buf, "%s", path);
  for (;;) {
    size_t off;
    if (text_find(ld->text, ld->len, buf, &off)) {
      text_linecol(ld->text, ld->len, off, line, col);
      return 1;
    }
    char *cut = strrchr(buf, '[');
    char *dot = strrchr(buf, '.');
    if (dot > cut) cut = dot;
    if (!cut || cut == buf) return 0;
    *cut = '\0';
  }
}

/* An error about key path `key`, located at path `at` (NULL: at key). */
static pneu_status fail(const loader *ld, pneu_status code, const char *at, const char *key,
                        const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 5, 6)))
#endif
    ;

static pneu_status fail(const loader *ld, pneu_status code, const char *at, const char *key,
                        const char *fmt, ...) {
  char body[PNEU_ERROR_MAX];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(body, sizeof body, fmt, ap);
  va_end(ap);
  int line = 0, col = 0;
  if (ld->name && !locate(ld, at ? at : key, &line, &col)) line = 0;
  return emit(ld, code, line, col, key, body);
}

/* ------------------------------------------------------------------------------------------ */
/* Values                                                                                      */

static const char *json_kind(const json_t *v) {
  switch (json_typeof(v)) {
    case JSON_OBJECT: return "object";
    case JSON_ARRAY: return "array";
    case JSON_STRING: return "string";
    case JSON_INTEGER:
    case JSON_REAL: return "number";
    case JSON_TRUE:
    case JSON_FALSE: return "boolean";
    case JSON_NULL: return "null";
  }
  return "value";
}

/* "[min, max] unit" of a table's y. */
static void y_range_text(const pneu_param_info *in, char *buf, size_t size) {
  snprintf(buf, size, "%c%g, %g%c %s", in->range_flags & PNEU_RANGE_MIN_OPEN ? '(' : '[', in->min,
           in->max, in->range_flags & PNEU_RANGE_MAX_OPEN ? ')' : ']',
           strcmp(in->unit, "1") == 0 ? "(dimensionless)" : in->unit);
}

static int key_is_relative_pressure(const pneu_param_info *in) {
  const char *last = strrchr(in->key, '.');
  last = last ? last + 1 : in->key;
  if (strcmp(in->key, "gas.p_atm") == 0 || strcmp(in->key, "brake.p_engage") == 0) return 1;
  if (strncmp(last, "dp", 2) == 0) return 1;
  if (in->desc && (strstr(in->desc, "gauge") || strstr(in->desc, "difference"))) return 1;
  return 0;
}

/* "gauge" is accepted for absolute pressures only (not for p_atm itself nor for differences). */
static int gauge_allowed(const pneu_param_info *in) {
  return strcmp(in->unit, "Pa") == 0 && !key_is_relative_pressure(in);
}

/* A real from a JSON number (SI) or "<number> <unit>" string; `shown` echoes it for messages. */
static pneu_status get_real(const loader *ld, const json_t *v, const char *unit, int gauge,
                            const char *at, const char *key, const char *what, double *out,
                            char *shown, size_t shown_size) {
  char num[40];
  if (json_is_number(v)) {
    *out = json_number_value(v);
    if (!isfinite(*out))
      return fail(ld, PNEU_ERANGE, at, key, "%s%s is not a finite number", what, "value");
    pneu_json_fmt_num(*out, shown, shown_size);
    return PNEU_OK;
  }
  if (json_is_string(v)) {
    pneu_error ue;
    pneu_error_clear(&ue);
    const char *s = json_string_value(v);
    pneu_status st = pneu_units_convert(s, unit, gauge, ld->p->gas.p_atm, out, &ue);
    if (st != PNEU_OK) return fail(ld, st, at, key, "%s%s", what, ue.message);
    pneu_json_fmt_num(*out, num, sizeof num);
    snprintf(shown, shown_size, "%s (\"%.60s\")", num, s);
    return PNEU_OK;
  }
  return fail(ld, PNEU_ETYPE, at, key,
              "%sexpected a number or a \"<number> <unit>\" string, got %s", what, json_kind(v));
}

static pneu_status apply_real(const loader *ld, const pneu_param_info *in, const json_t *v) {
  double x;
  char shown[160], range[160];
  pneu_status st = get_real(ld, v, in->unit, gauge_allowed(in), NULL, in->key, "", &x, shown,
                            sizeof shown);
  if (st != PNEU_OK) return st;
  if (!pneu_param_in_range(in, x)) {
    pneu_param_range_text(in, range, sizeof range);
    return fail(ld, PNEU_ERANGE, NULL, in->key, "%s is out of range %s", shown, range);
  }
  *(double *)pneu_param_ptr(ld->p, in) = x;
  return PNEU_OK;
}

/* "\"a\", \"b\" or \"c\"" */
static void enum_choices(const pneu_param_info *in, char *buf, size_t size) {
  size_t used = 0, count = 0;
  buf[0] = '\0';
  while (in->enum_names[count]) ++count;
  for (size_t i = 0; i < count && used < size; ++i)
    used += (size_t)snprintf(buf + used, size - used, "%s\"%s\"",
                             i == 0 ? "" : i + 1 == count ? " or " : ", ", in->enum_names[i]);
}

static pneu_status apply_enum(const loader *ld, const pneu_param_info *in, const json_t *v) {
  char choices[256];
  enum_choices(in, choices, sizeof choices);
  if (!json_is_string(v))
    return fail(ld, PNEU_ETYPE, NULL, in->key, "expected %s, got %s", choices, json_kind(v));
  const char *s = json_string_value(v);
  for (int i = 0; in->enum_names[i]; ++i) {
    if (strcmp(in->enum_names[i], s) == 0) {
      *(int *)pneu_param_ptr(ld->p, in) = i;
      return PNEU_OK;
    }
  }
  return fail(ld, PNEU_ERANGE, NULL, in->key, "unknown value \"%.60s\"; expected %s", s, choices);
}

static pneu_status apply_table(const loader *ld, const pneu_param_info *in, const json_t *v) {
  char at[PATH_CAP], what[48], sx[160], sy[160], prev[160], range[160];
  if (!json_is_array(v))
    return fail(ld, PNEU_ETYPE, NULL, in->key, "expected a table [[x, y], ...], got %s",
                json_kind(v));
  size_t n = json_array_size(v);
  if (n == 0)
    return fail(ld, PNEU_ERANGE, NULL, in->key, "empty table; give 1 to %d [x, y] points",
                PNEU_TABLE_MAX);
  if (n > PNEU_TABLE_MAX) {
    snprintf(at, sizeof at, "%s[%d]", in->key, PNEU_TABLE_MAX);
    return fail(ld, PNEU_ERANGE, at, in->key, "%zu points; at most %d are allowed", n,
                PNEU_TABLE_MAX);
  }
  pneu_table t;
  memset(&t, 0, sizeof t);
  t.n = (int)n;
  for (size_t i = 0; i < n; ++i) {
    const json_t *pt = json_array_get(v, i);
    snprintf(at, sizeof at, "%s[%zu]", in->key, i);
    snprintf(what, sizeof what, "point %zu: ", i + 1);
    if (!json_is_array(pt))
      return fail(ld, PNEU_ETYPE, at, in->key, "point %zu: expected an [x, y] pair, got %s",
                  i + 1, json_kind(pt));
    if (json_array_size(pt) != 2)
      return fail(ld, PNEU_ETYPE, at, in->key,
                  "point %zu: expected an [x, y] pair, got an array of %zu value%s", i + 1,
                  json_array_size(pt), json_array_size(pt) == 1 ? "" : "s");
    char atx[PATH_CAP + 8], aty[PATH_CAP + 8];
    snprintf(atx, sizeof atx, "%s[0]", at);
    snprintf(aty, sizeof aty, "%s[1]", at);
    pneu_status st = get_real(ld, json_array_get(pt, 0), "m", 0, atx, in->key, what, &t.x[i],
                              sx, sizeof sx);
    if (st != PNEU_OK) return st;
    st = get_real(ld, json_array_get(pt, 1), in->unit, 0, aty, in->key, what, &t.y[i], sy,
                  sizeof sy);
    if (st != PNEU_OK) return st;
    if (!pneu_param_in_range(in, t.y[i])) {
      y_range_text(in, range, sizeof range);
      return fail(ld, PNEU_ERANGE, aty, in->key, "point %zu: y = %s is out of range %s", i + 1,
                  sy, range);
    }
    if (i > 0 && !(t.x[i] > t.x[i - 1]))
      return fail(ld, PNEU_ECONSIST, atx, in->key,
                  "point %zu: x = %s is not greater than the previous x = %s; x must be strictly "
                  "increasing",
                  i + 1, sx, prev);
    memcpy(prev, sx, sizeof prev);
  }
  *(pneu_table *)pneu_param_ptr(ld->p, in) = t;
  return PNEU_OK;
}

static pneu_status apply(const loader *ld, const pneu_param_info *in, const json_t *v) {
  switch (in->kind) {
    case PNEU_PARAM_REAL: return apply_real(ld, in, v);
    case PNEU_PARAM_ENUM: return apply_enum(ld, in, v);
    case PNEU_PARAM_TABLE: return apply_table(ld, in, v);
  }
  return fail(ld, PNEU_EINVAL, NULL, in->key, "internal: unknown parameter kind %d", (int)in->kind);
}

/* ------------------------------------------------------------------------------------------ */
/* Keys                                                                                        */

/* 1 if some parameter key starts with "prefix.". */
static int is_section(const char *prefix) {
  size_t count, n = strlen(prefix);
  const pneu_param_info *tab = pneu_param_table(&count);
  for (size_t i = 0; i < count; ++i)
    if (strncmp(tab[i].key, prefix, n) == 0 && tab[i].key[n] == '.') return 1;
  return 0;
}

static size_t edit_distance(const char *a, size_t la, const char *b, size_t lb) {
  size_t row[PATH_CAP + 1];
  if (la > PATH_CAP || lb > PATH_CAP) return (size_t)-1;
  for (size_t j = 0; j <= lb; ++j) row[j] = j;
  for (size_t i = 1; i <= la; ++i) {
    size_t diag = row[0];
    row[0] = i;
    for (size_t j = 1; j <= lb; ++j) {
      size_t up = row[j];
      size_t best = diag + (a[i - 1] != b[j - 1]);
      if (up + 1 < best) best = up + 1;
      if (row[j - 1] + 1 < best) best = row[j - 1] + 1;
      row[j] = best;
      diag = up;
    }
  }
  return row[lb];
}

static size_t count_dots(const char *s, size_t n) {
  size_t d = 0;
  for (size_t i = 0; i < n; ++i) d += s[i] == '.';
  return d;
}

/* " (did you mean \"carriage.mass\"?)" or "". */
static void suggest(const char *key, char *buf, size_t size) {
  size_t count, lk = strlen(key), dk = count_dots(key, lk), best = (size_t)-1;
  const pneu_param_info *tab = pneu_param_table(&count);
  const char *lastk = strrchr(key, '.');
  lastk = lastk ? lastk + 1 : key;
  const char *cand = NULL;
  size_t cand_len = 0;
  size_t ll = strlen(lastk), limit = ll / 3 < 3 ? ll / 3 : 3;
  if (limit < 1) limit = 1;
  buf[0] = '\0';
  for (size_t i = 0; i < count; ++i) {
    const char *k = tab[i].key;
    /* the key itself and each of its sections, at the same depth as the unknown key; the
     * distance is at least the length difference, so far longer or shorter keys are skipped */
    for (size_t end = 0;; ++end) {
      if (k[end] != '.' && k[end] != '\0') continue;
      if (count_dots(k, end) == dk && (lk > end ? lk - end : end - lk) <= limit) {
        size_t d = edit_distance(key, lk, k, end);
        if (d < best) {
          best = d;
          cand = k;
          cand_len = end;
        }
      }
      if (k[end] == '\0') break;
    }
  }
  if (cand && best <= limit) {
    snprintf(buf, size, " (did you mean \"%.*s\"?)", (int)cand_len, cand);
    return;
  }
  /* Same name in another section, e.g. cylinder.mass -> carriage.mass. */
  for (size_t i = 0; i < count && dk > 0; ++i) {
    const char *last = strrchr(tab[i].key, '.');
    if (last && strcmp(last + 1, lastk) == 0 && count_dots(tab[i].key, strlen(tab[i].key)) == dk) {
      snprintf(buf, size, " (did you mean \"%s\"?)", tab[i].key);
      return;
    }
  }
}

static pneu_status unknown_key(const loader *ld, const char *path, const char *key) {
  char hint[PATH_CAP + 32];
  if (strchr(key, '.'))
    snprintf(hint, sizeof hint, "; write nested objects instead of dotted keys");
  else
    suggest(path, hint, sizeof hint);
  return fail(ld, PNEU_EKEY, NULL, path, "unknown key%s", hint);
}

/* Apply every member of obj, whose key path is prefix ("" at the top). */
static pneu_status walk(const loader *ld, const json_t *obj, const char *prefix) {
  const char *k;
  const json_t *v;
  json_object_foreach((json_t *)obj, k, v) {
    char path[PATH_CAP];
    int w = snprintf(path, sizeof path, "%s%s%s", prefix, *prefix ? "." : "", k);
    if (w < 0 || (size_t)w >= sizeof path) return fail(ld, PNEU_EKEY, NULL, path, "unknown key");
    const pneu_param_info *in = strchr(k, '.') || !*k ? NULL : pneu_param_find(path);
    pneu_status st;
    if (in) {
      st = apply(ld, in, v);
      if (st != PNEU_OK) return st;
    } else if (*k && !strchr(k, '.') && is_section(path)) {
      if (!json_is_object(v))
        return fail(ld, PNEU_ETYPE, NULL, path,
                    "expected an object (a section of parameters), got %s", json_kind(v));
      st = walk(ld, v, path);
      if (st != PNEU_OK) return st;
    } else if (k[0] == '_') {
      continue; /* comment */
    } else if (strcmp(k, "$comment") == 0 || (!*prefix && strcmp(k, "description") == 0)) {
      if (!json_is_string(v))
        return fail(ld, PNEU_ETYPE, NULL, path, "a comment must be a string, got %s",
                    json_kind(v));
    } else {
      return unknown_key(ld, path, k);
    }
  }
  return PNEU_OK;
}

/* ------------------------------------------------------------------------------------------ */
/* Loading                                                                                     */

/* Earliest parameter key named in msg that is present in the text; 1 if found. */
static int locate_key_in_message(const loader *ld, const char *msg, int *line, int *col) {
  size_t count;
  const pneu_param_info *tab = pneu_param_table(&count);
  const char *best = NULL;
  size_t best_len = 0;
  for (size_t i = 0; i < count; ++i) {
    size_t kl = strlen(tab[i].key);
    for (const char *hit = strstr(msg, tab[i].key); hit; hit = strstr(hit + 1, tab[i].key)) {
      char before = hit > msg ? hit[-1] : ' ', after = hit[kl];
      int word = !(before == '.' || before == '_' || (before >= 'a' && before <= 'z') ||
                   (before >= 'A' && before <= 'Z') || (before >= '0' && before <= '9')) &&
                 !(after == '.' || after == '_' || (after >= 'a' && after <= 'z') ||
                   (after >= 'A' && after <= 'Z') || (after >= '0' && after <= '9'));
      size_t off;
      if (word && (!best || hit < best || (hit == best && kl > best_len)) &&
          text_find(ld->text, ld->len, tab[i].key, &off)) {
        best = hit;
        best_len = kl;
        text_linecol(ld->text, ld->len, off, line, col);
        break;
      }
    }
  }
  return best != NULL;
}

pneu_status pneu_params_load_string(pneu_params *p, const char *text, size_t len,
                                    const char *name, pneu_error *err) {
  pneu_error_clear(err);
  if (!name) name = "<string>";
  if (!p || (!text && len))
    return pneu_error_set(err, PNEU_EINVAL, "%s: no parameters or no text to load", name);
  loader ld = {name, text ? text : "", len, NULL, err};

  size_t first = 0;
  while (first < len && sc_is_ws(text[first])) ++first;
  if (first == len)
    return emit(&ld, PNEU_EPARSE, 1, 1, NULL,
                len ? "the file holds only white space; expected a JSON object of parameters"
                    : "empty file; expected a JSON object of parameters");
  if (len >= 3 && (unsigned char)text[0] == 0xEF && (unsigned char)text[1] == 0xBB &&
      (unsigned char)text[2] == 0xBF)
    return emit(&ld, PNEU_EPARSE, 1, 1, NULL,
                "the file starts with a UTF-8 byte order mark (BOM); save it as UTF-8 without BOM");

  json_error_t je;
  json_t *root = json_loadb(text, len, JSON_REJECT_DUPLICATES | JSON_DECODE_ANY, &je);
  if (!root) {
    char body[PNEU_ERROR_MAX];
    if (json_error_code(&je) == json_error_duplicate_key && je.position > 0) {
      /* jansson stops right after the second occurrence of the key. */
      scanner s;
      sc_init(&s, text, len);
      s.before = (size_t)je.position;
      sc_value(&s, 0, 0);
      if (s.have_last) {
        int line, col, l1, c1;
        size_t off1;
        text_linecol(text, len, s.last_off, &line, &col);
        const char *last = strrchr(s.last_path, '.');
        last = last ? last + 1 : s.last_path;
        if (text_find(text, len, s.last_path, &off1) && off1 < s.last_off) {
          text_linecol(text, len, off1, &l1, &c1);
          snprintf(body, sizeof body, "duplicate key \"%.200s\" (%.200s is first given at %d:%d)",
                   last, s.last_path, l1, c1);
        } else {
          snprintf(body, sizeof body, "duplicate key \"%.200s\"", last);
        }
        return emit(&ld, PNEU_EKEY, line, col, NULL, body);
      }
      snprintf(body, sizeof body, "duplicate key: %s", je.text);
      return emit(&ld, PNEU_EKEY, je.line > 0 ? je.line : 1, je.column > 0 ? je.column : 1, NULL,
                  body);
    }
    snprintf(body, sizeof body, "invalid JSON: %s", je.text);
    return emit(&ld, PNEU_EPARSE, je.line > 0 ? je.line : 1, je.column > 0 ? je.column : 1, NULL,
                body);
  }
  if (!json_is_object(root)) {
    int line, col;
    char body[160];
    text_linecol(text, len, first, &line, &col);
    snprintf(body, sizeof body, "expected a JSON object {...} of parameters at the top level, got %s",
             json_kind(root));
    json_decref(root);
    return emit(&ld, PNEU_ETYPE, line, col, NULL, body);
  }

  pneu_params work = *p;
  ld.p = &work;
  pneu_status st = PNEU_OK;
  /* gas.p_atm first: "... gauge" values anywhere in the file are relative to it. */
  const json_t *gas = json_object_get(root, "gas");
  const json_t *patm = json_is_object(gas) ? json_object_get(gas, "p_atm") : NULL;
  const pneu_param_info *patm_info = pneu_param_find("gas.p_atm");
  if (patm && patm_info) st = apply(&ld, patm_info, patm);
  if (st == PNEU_OK) st = walk(&ld, root, "");
  json_decref(root);
  if (st != PNEU_OK) return st;

  pneu_error verr;
  pneu_error_clear(&verr);
  st = pneu_params_validate(&work, &verr);
  if (st != PNEU_OK) {
    int line = 0, col = 0;
    if (!locate_key_in_message(&ld, verr.message, &line, &col)) line = 0;
    return emit(&ld, st, line, col, NULL, verr.message);
  }
  *p = work;
  pneu_error_clear(err);
  return PNEU_OK;
}

pneu_status pneu_params_load_file(pneu_params *p, const char *path, pneu_error *err) {
  pneu_error_clear(err);
  if (!p || !path) return pneu_error_set(err, PNEU_EINVAL, "no parameters or no file to load");
  char *buf;
  size_t len;
  int e;
  switch (pneu_text_read(path, FILE_MAX, &buf, &len, &e)) {
    case PNEU_TEXT_OK: break;
    case PNEU_TEXT_OPEN:
      return pneu_error_set(err, PNEU_EIO, "%s: cannot open: %s", path, strerror(e));
    case PNEU_TEXT_READ:
      return pneu_error_set(err, PNEU_EIO, "%s: read error: %s", path, strerror(e));
    case PNEU_TEXT_TOOBIG:
      return pneu_error_set(err, PNEU_EIO, "%s: file larger than %u MiB; not a parameter file",
                            path, FILE_MAX >> 20);
    default: return pneu_error_set(err, PNEU_ENOMEM, "%s: out of memory", path);
  }
  pneu_status st = pneu_params_load_string(p, buf, len, path, err);
  free(buf);
  return st;
}

/* ------------------------------------------------------------------------------------------ */
/* --set key.path=value                                                                        */

pneu_status pneu_params_set(pneu_params *p, const char *assignment, pneu_error *err) {
  pneu_error_clear(err);
  if (!p || !assignment) return pneu_error_set(err, PNEU_EINVAL, "--set: no parameters or no assignment");
  loader ld = {NULL, NULL, 0, p, err};
  const char *eq = strchr(assignment, '=');
  if (!eq) {
    pneu_error_set(err, PNEU_EINVAL, "--set %.200s: expected key.path=value", assignment);
    one_line(err);
    return PNEU_EINVAL;
  }
  const char *kb = assignment, *ke = eq;
  while (kb < ke && sc_is_ws(*kb)) ++kb;
  while (ke > kb && sc_is_ws(ke[-1])) --ke;
  char key[PATH_CAP];
  if (ke == kb || (size_t)(ke - kb) >= sizeof key) {
    pneu_error_set(err, PNEU_EINVAL, "--set %.200s: expected key.path=value with a key",
                   assignment);
    one_line(err);
    return PNEU_EINVAL;
  }
  memcpy(key, kb, (size_t)(ke - kb));
  key[ke - kb] = '\0';

  const pneu_param_info *in = pneu_param_find(key);
  if (!in) {
    if (is_section(key))
      return fail(&ld, PNEU_EKEY, NULL, key,
                  "is a section, not a parameter; set one of its keys, e.g. %s.<name>", key);
    char hint[PATH_CAP + 32];
    suggest(key, hint, sizeof hint);
    return fail(&ld, PNEU_EKEY, NULL, key, "unknown key%s", hint);
  }

  const char *vb = eq + 1, *ve = eq + strlen(eq);
  while (vb < ve && sc_is_ws(*vb)) ++vb;
  while (ve > vb && sc_is_ws(ve[-1])) --ve;
  if (vb == ve) return fail(&ld, PNEU_EPARSE, NULL, key, "empty value");

  json_error_t je;
  json_t *v = json_loadb(vb, (size_t)(ve - vb), JSON_DECODE_ANY | JSON_REJECT_DUPLICATES, &je);
  if (!v) {
    if (in->kind == PNEU_PARAM_TABLE)
      return fail(&ld, PNEU_EPARSE, NULL, key, "not a JSON table [[x, y], ...] (column %d: %s)",
                  je.column, je.text);
    /* Bare text such as 40 mm or circuit; 'single quotes' are removed. */
    if (ve - vb >= 2 && *vb == '\'' && ve[-1] == '\'') ++vb, --ve;
    v = json_stringn(vb, (size_t)(ve - vb));
    if (!v) return fail(&ld, PNEU_EPARSE, NULL, key, "the value is not valid UTF-8 text");
  }
  pneu_status st = apply(&ld, in, v);
  json_decref(v);
  if (st == PNEU_OK) pneu_error_clear(err);
  return st;
}

/* ------------------------------------------------------------------------------------------ */
/* Writing                                                                                     */

int pneu_json_put_string(FILE *f, const char *s) {
  if (fputc('"', f) == EOF) return -1;
  for (const unsigned char *c = (const unsigned char *)s; *c; ++c) {
    int rc;
    if (*c == '"' || *c == '\\')
      rc = fprintf(f, "\\%c", *c);
    else if (*c < 0x20 || *c == 0x7f)
      rc = fprintf(f, "\\u%04x", *c);
    else
      rc = fputc(*c, f) == EOF ? -1 : 0;
    if (rc < 0) return -1;
  }
  return fputc('"', f) == EOF ? -1 : 0;
}

void pneu_json_fmt_num(double v, char *buf, size_t size) {
  snprintf(buf, size, "%.15g", v);
  if (strtod(buf, NULL) != v) snprintf(buf, size, "%.17g", v);
}

static int put_value(FILE *f, const json_t *v, int indent) {
  switch (json_typeof(v)) {
    case JSON_OBJECT: {
      const char *k;
      json_t *m;
      size_t i = 0, n = json_object_size(v);
      if (fputs("{\n", f) == EOF) return -1;
      json_object_foreach((json_t *)v, k, m) {
        if (fprintf(f, "%*s", indent + 2, "") < 0 || pneu_json_put_string(f, k) < 0 ||
            fputs(": ", f) == EOF || put_value(f, m, indent + 2) < 0 ||
            fputs(++i < n ? ",\n" : "\n", f) == EOF)
          return -1;
      }
      return fprintf(f, "%*s}", indent, "") < 0 ? -1 : 0;
    }
    case JSON_ARRAY: {
      if (fputc('[', f) == EOF) return -1;
      for (size_t i = 0; i < json_array_size(v); ++i)
        if ((i && fputs(", ", f) == EOF) || put_value(f, json_array_get(v, i), indent) < 0)
          return -1;
      return fputc(']', f) == EOF ? -1 : 0;
    }
    case JSON_STRING: return pneu_json_put_string(f, json_string_value(v));
    case JSON_INTEGER:
    case JSON_REAL: return fprintf(f, "%.17g", json_number_value(v)) < 0 ? -1 : 0;
    case JSON_TRUE: return fputs("true", f) == EOF ? -1 : 0;
    case JSON_FALSE: return fputs("false", f) == EOF ? -1 : 0;
    case JSON_NULL: return fputs("null", f) == EOF ? -1 : 0;
  }
  return -1;
}

/* The object at the key path's section (creating sections), and the leaf name. */
static json_t *section_of(json_t *root, const char *key, const char **leaf) {
  json_t *obj = root;
  const char *s = key;
  for (const char *dot; (dot = strchr(s, '.')); s = dot + 1) {
    char part[PATH_CAP];
    size_t n = (size_t)(dot - s);
    if (n >= sizeof part) return NULL;
    memcpy(part, s, n);
    part[n] = '\0';
    json_t *sub = json_object_get(obj, part);
    if (!sub) {
      sub = json_object();
      if (!sub || json_object_set_new(obj, part, sub) != 0) return NULL;
    } else if (!json_is_object(sub)) {
      return NULL;
    }
    obj = sub;
  }
  *leaf = s;
  return obj;
}

static pneu_status build_tree(const pneu_params *p, json_t *root, pneu_error *err) {
  size_t count;
  const pneu_param_info *tab = pneu_param_table(&count);
  for (size_t i = 0; i < count; ++i) {
    const pneu_param_info *in = &tab[i];
    const void *f = (const char *)p + in->offset;
    const char *leaf;
    json_t *obj = section_of(root, in->key, &leaf), *v = NULL;
    if (!obj)
      return pneu_error_set(err, PNEU_EINVAL, "write parameters: internal: key %s clashes with a parameter",
                            in->key);
    if (in->kind == PNEU_PARAM_REAL) {
      double x = *(const double *)f;
      if (!isfinite(x))
        return pneu_error_set(err, PNEU_ERANGE, "write parameters: %s: %g is not a finite number",
                              in->key, x);
      v = json_real(x);
    } else if (in->kind == PNEU_PARAM_ENUM) {
      int e = *(const int *)f, n = 0;
      while (in->enum_names[n]) ++n;
      if (e < 0 || e >= n)
        return pneu_error_set(err, PNEU_ERANGE, "write parameters: %s: %d is not a valid value",
                              in->key, e);
      v = json_string(in->enum_names[e]);
    } else {
      const pneu_table *t = f;
      if (t->n < 1 || t->n > PNEU_TABLE_MAX)
        return pneu_error_set(err, PNEU_ERANGE, "write parameters: %s: %d points, expected 1 to %d",
                              in->key, t->n, PNEU_TABLE_MAX);
      v = json_array();
      for (int k = 0; v && k < t->n; ++k) {
        if (!isfinite(t->x[k]) || !isfinite(t->y[k])) {
          json_decref(v);
          return pneu_error_set(err, PNEU_ERANGE,
                                "write parameters: %s: point %d is not finite", in->key, k + 1);
        }
        json_t *pt = json_pack("[ff]", t->x[k], t->y[k]);
        if (!pt || json_array_append_new(v, pt) != 0) {
          json_decref(v);
          v = NULL;
        }
      }
    }
    if (!v || json_object_set_new(obj, leaf, v) != 0)
      return pneu_error_set(err, PNEU_ENOMEM, "write parameters: out of memory");
  }
  return PNEU_OK;
}

pneu_status pneu_params_write_json(const pneu_params *p, FILE *f, pneu_error *err) {
  pneu_error_clear(err);
  if (!p || !f) return pneu_error_set(err, PNEU_EINVAL, "write parameters: no parameters or no file");
  json_t *root = json_object();
  if (!root) return pneu_error_set(err, PNEU_ENOMEM, "write parameters: out of memory");
  json_t *comment = json_string(
      "pneudrive parameters: SI units (m, kg, s, N, K), pressures absolute in Pa; a value may "
      "also be written as \"<number> <unit>\", e.g. \"40 mm\", \"6 bar\", \"5 bar gauge\"");
  if (!comment || json_object_set_new(root, "$comment", comment) != 0) {
    json_decref(root);
    return pneu_error_set(err, PNEU_ENOMEM, "write parameters: out of memory");
  }
  pneu_status st = build_tree(p, root, err);
  if (st == PNEU_OK) {
    errno = 0;
    if (put_value(f, root, 0) < 0 || fputc('\n', f) == EOF || fflush(f) != 0 || ferror(f)) {
      int e = errno ? errno : EIO;
      st = pneu_error_set(err, PNEU_EIO, "write parameters: %s", strerror(e));
    }
  }
  json_decref(root);
  return st;
}

/* ------------------------------------------------------------------------------------------ */
/* Shared with other readers of JSON files (src/io/jsonpos.h)                                  */

int pneu_json_locate(const char *text, size_t len, const char *path, int *line, int *col) {
  size_t off;
  if (!text_find(text, len, path, &off)) return 0;
  text_linecol(text, len, off, line, col);
  return 1;
}
