/*
 * Writing a complete parameter file (include/pneudrive/io.h): every parameter of the table as an
 * SI number, an enum name or a table, nested along the dotted keys; and the JSON string and
 * number writers shared with the other JSON outputs (src/io/jsonpos.h).
 */
#define _POSIX_C_SOURCE 200809L

#include <errno.h>
#include <jansson.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "pneudrive/io.h"
#include "io/config.h"
#include "io/jsonpos.h"

#define KEY_CAP 512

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
    char part[KEY_CAP];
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
      if (strcmp(in->key, "sim.pressure_reference") == 0) e = 0; /* the values are absolute */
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
  if (st == PNEU_OK && p->netlist.n > 0) { /* the file's own netlist, kept */
    json_t *net = pneu_cfg_netlist_json(&p->netlist, &p->sequence);
    if (!net || json_object_set_new(root, "netlist", net) != 0)
      st = pneu_error_set(err, PNEU_ENOMEM, "write parameters: out of memory");
  }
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

