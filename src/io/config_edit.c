/*
 * Editing a parameter file in place (include/pneudrive/io.h, pneu_params_edit_file): what tune
 * and fit write with -o. The user's file is kept byte for byte but for the values that differ
 * from what it gives (the tuned or fitted keys, and --set ones): each is replaced where it
 * stands, in the unit it was written in ("310 mm" -> "314.437 mm": only the number of the
 * string changes, the unit's spelling and any gauge mark stay; a bare number stays a bare SI
 * number, gauge under sim.pressure_reference = gauge), a key the file does not give is added at
 * the head of its section (created if need be) in the key's display unit. The edited text is
 * loaded again and must give the same values (a real within 1e-12 relative, the rest exactly)
 * before it is written.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "io/config.h"
#include "io/jsonpos.h"
#include "io/textfile.h"
#include "io/units.h"

#define KEY_CAP 512
#define VALUE_CAP (PNEU_TABLE_MAX * 60 + 64)

typedef struct text_buf {
  char *s;
  size_t n;
} text_buf;

/* Replace [a, b) of t by rep; 0 if out of memory. */
static int splice(text_buf *t, size_t a, size_t b, const char *rep) {
  const size_t r = strlen(rep), n = t->n - (b - a) + r;
  char *s = malloc(n + 1);
  if (!s) return 0;
  memcpy(s, t->s, a);
  memcpy(s + a, rep, r);
  memcpy(s + a + r, t->s + b, t->n - b);
  s[n] = '\0';
  free(t->s);
  t->s = s;
  t->n = n;
  return 1;
}

static int is_gauge_key(const pneu_param_info *in) { return (in->flags & PNEU_PARAM_GAUGE_OK) != 0; }

/* The shortest "%.Ng" of v (N = 15..17) for which text(num) converts back to si exactly. */
static void shortest(double v, double si, const char *pre, const char *post,
                     const pneu_param_info *in, const pneu_params *file, char *buf, size_t size) {
  for (int d = 15; d <= 17; ++d) {
    char num[40], whole[VALUE_CAP];
    double back;
    pneu_error e;
    snprintf(num, sizeof num, "%.*g", d, v);
    snprintf(whole, sizeof whole, "%s%s%s", pre, num, post);
    snprintf(buf, size, "%s", num);
    if (pneu_units_convert_as(whole, in->unit, is_gauge_key(in),
                              is_gauge_key(in) && file->sim.pressure_reference == 1,
                              file->gas.p_atm, &back, &e) == PNEU_OK &&
        back == si)
      return;
  }
}

/* The new JSON text of a real si, where the file gave old (NULL: it gives none). */
static void real_text(const pneu_param_info *in, double si, const pneu_params *file,
                      const char *old, size_t old_len, char *buf, size_t size) {
  const int gauge = is_gauge_key(in) && file->sim.pressure_reference == 1;
  char num[40];
  if (old && old_len >= 2 && old[0] == '"') { /* "<number> <unit>": only the number changes */
    char str[VALUE_CAP], unit[200];
    double a, b;
    size_t k = old_len - 2 < sizeof str - 1 ? old_len - 2 : sizeof str - 1;
    memcpy(str, old + 1, k);
    str[k] = '\0';
    const char *q = str;
    while (*q == ' ' || *q == '\t') ++q;
    size_t lead = (size_t)(q - str), nlen = strspn(q, "+-0123456789.eE");
    if (pneu_units_map(str, in->unit, is_gauge_key(in), gauge, file->gas.p_atm, &a, &b, unit,
                       sizeof unit)) {
      shortest((si - b) / a, si, "", q + nlen, in, file, num, sizeof num);
      snprintf(buf, size, "\"%.*s%s%s\"", (int)lead, str, num, q + nlen);
      return;
    }
  }
  double s = 1;
  const char *u = old ? NULL : pneu_param_display_unit(in, &s);
  const double off = gauge ? file->gas.p_atm : 0;
  if (u) {
    char post[64];
    snprintf(post, sizeof post, " %s", u);
    shortest((si - off) / s, si, "", post, in, file, num, sizeof num);
    snprintf(buf, size, "\"%s %s\"", num, u);
  } else {
    pneu_json_fmt_num(si - off, buf, size);
  }
}

static void value_text(const pneu_param_info *in, const void *f, const pneu_params *file,
                       const char *old, size_t old_len, char *buf, size_t size) {
  if (in->kind == PNEU_PARAM_REAL) {
    real_text(in, *(const double *)f, file, old, old_len, buf, size);
  } else if (in->kind == PNEU_PARAM_ENUM) {
    snprintf(buf, size, "\"%s\"", in->enum_names[*(const int *)f]);
  } else {
    const pneu_table *t = f;
    size_t used = (size_t)snprintf(buf, size, "[");
    for (int k = 0; k < t->n && used < size; ++k) {
      char x[40], y[40];
      pneu_json_fmt_num(t->x[k], x, sizeof x);
      pneu_json_fmt_num(t->y[k], y, sizeof y);
      used += (size_t)snprintf(buf + used, size - used, "%s[%s, %s]", k ? ", " : "", x, y);
    }
    if (used < size) snprintf(buf + used, size - used, "]");
  }
}

/* Add "key": value to the object at path `section` ("" the top level) of t; a section the file
 * lacks is created inside its parent. 0 if out of memory or the text has no such object. */
static int insert(text_buf *t, const char *key, const char *value) {
  char sec[KEY_CAP], member[KEY_CAP + VALUE_CAP];
  snprintf(sec, sizeof sec, "%s", key);
  const char *leaf = key;
  /* the deepest section of key that the file has */
  size_t a = 0, b = 0;
  for (;;) {
    char *dot = strrchr(sec, '.');
    if (!dot) {
      sec[0] = '\0';
      break;
    }
    *dot = '\0';
    if (pneu_json_value_span(t->s, t->n, sec, &a, &b)) break;
  }
  leaf = key + (sec[0] ? strlen(sec) + 1 : 0);
  if (!sec[0]) {
    a = 0;
    while (a < t->n && pneu_json_is_ws(t->s[a])) ++a;
  }
  if (a >= t->n || t->s[a] != '{') return 0;
  /* "leaf": value, or "first": {"rest": ... value} for sections the file lacks */
  size_t used = 0, opened = 0;
  for (const char *p = leaf, *d; (d = strchr(p, '.')); p = d + 1, ++opened)
    used += (size_t)snprintf(member + used, sizeof member - used, "\"%.*s\": {", (int)(d - p), p);
  const char *last = strrchr(leaf, '.');
  used += (size_t)snprintf(member + used, sizeof member - used, "\"%s\": %s",
                           last ? last + 1 : leaf, value);
  while (opened-- && used < sizeof member) used += (size_t)snprintf(member + used, sizeof member - used, "}");
  /* after "{": the white space that follows it, repeated, keeps the layout of the members */
  size_t w = a + 1;
  while (w < t->n && pneu_json_is_ws(t->s[w])) ++w;
  const int empty = w < t->n && t->s[w] == '}';
  char *rep = malloc(strlen(member) + (w - a) + 4);
  if (!rep) return 0;
  sprintf(rep, "%.*s%s%s", (int)(w - a - 1), t->s + a + 1, member,
          empty ? "" : w == a + 1 ? ", " : ",");
  const int ok = splice(t, a + 1, a + 1, rep);
  free(rep);
  return ok;
}

static int same_value(const pneu_param_info *in, const void *x, const void *y, double rel) {
  if (in->kind == PNEU_PARAM_REAL) {
    const double a = *(const double *)x, b = *(const double *)y;
    return a == b || fabs(a - b) <= rel * fmax(fabs(a), fabs(b));
  }
  if (in->kind == PNEU_PARAM_ENUM) return *(const int *)x == *(const int *)y;
  const pneu_table *s = x, *t = y;
  return s->n == t->n && memcmp(s->x, t->x, sizeof s->x[0] * (size_t)s->n) == 0 &&
         memcmp(s->y, t->y, sizeof s->y[0] * (size_t)s->n) == 0;
}

pneu_status pneu_params_edit_file(const char *path, const pneu_params *p, FILE *out,
                                  int *edited, pneu_error *err) {
  pneu_error_clear(err);
  if (edited) *edited = 0;
  if (!path || !p || !out) return pneu_error_set(err, PNEU_EINVAL, "edit parameters: no file");
  char *raw;
  size_t len;
  int e;
  if (pneu_text_read(path, PNEU_PARAMS_FILE_MAX, &raw, &len, &e) != PNEU_TEXT_OK)
    return pneu_error_set(err, PNEU_EIO, "%s: cannot read it again to edit it", path);
  text_buf t = {raw, len};
  pneu_params *file = malloc(sizeof *file), *back = malloc(sizeof *back);
  pneu_status st = PNEU_OK;
  if (!file || !back) {
    st = pneu_error_set(err, PNEU_ENOMEM, "edit parameters: out of memory");
    goto done;
  }
  pneu_params_default(file);
  if ((st = pneu_params_load_string(file, t.s, t.n, path, err)) != PNEU_OK) goto done;
  if (memcmp(&file->netlist, &p->netlist, sizeof p->netlist) != 0) {
    st = pneu_error_set(err, PNEU_EINVAL, "%s: its netlist changed; it cannot be edited in place",
                        path);
    goto done;
  }
  size_t count;
  const pneu_param_info *tab = pneu_param_table(&count);
  char value[VALUE_CAP];
  for (size_t i = 0; i < count; ++i) {
    const pneu_param_info *in = &tab[i];
    const void *now = (const char *)p + in->offset, *was = (const char *)file + in->offset;
    if (strcmp(in->key, "sim.pressure_reference") == 0 || same_value(in, now, was, 0)) continue;
    size_t a, b;
    const int has = pneu_json_value_span(t.s, t.n, in->key, &a, &b);
    value_text(in, now, file, has ? t.s + a : NULL, has ? b - a : 0, value, sizeof value);
    if (!(has ? splice(&t, a, b, value) : insert(&t, in->key, value))) {
      st = pneu_error_set(err, PNEU_ENOMEM, "edit parameters: %s: out of memory", in->key);
      goto done;
    }
    if (edited) ++*edited;
  }
  /* the edited text must read back to p */
  pneu_params_default(back);
  if ((st = pneu_params_load_string(back, t.s, t.n, path, err)) != PNEU_OK) goto done;
  for (size_t i = 0; i < count; ++i) {
    const pneu_param_info *in = &tab[i];
    if (strcmp(in->key, "sim.pressure_reference") == 0 ||
        same_value(in, (const char *)p + in->offset, (const char *)back + in->offset, 1e-12))
      continue;
    st = pneu_error_set(err, PNEU_EINVAL, "%s: internal: the edited file reads %s back changed",
                        path, in->key);
    goto done;
  }
  if (fwrite(t.s, 1, t.n, out) != t.n || fflush(out) != 0)
    st = pneu_error_set(err, PNEU_EIO, "%s: write error", path);
done:
  free(t.s);
  free(file);
  free(back);
  return st;
}
