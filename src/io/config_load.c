/*
 * JSON parameter files and --set overrides (include/pneudrive/io.h), driven by the parameter
 * table (src/circuit/params.c).
 *
 * File format: one JSON object nested along the table's dotted keys,
 *   {"cylinder": {"bore": "40 mm", "stroke": 0.4}, "control": {"level": "program"},
 *    "valve": {"nozzle1_area": [[0, 3.1e-6], [0.306, 3.1e-6], [0.31, 3.1e-8]]}}
 *   - a real is a JSON number (SI) or a string "<number> <unit>" (pneu_units_convert); absolute
 *     pressures also take "<number> <unit> gauge" (adds gas.p_atm; a gas.p_atm given in the same
 *     file is applied first), and with sim.pressure_reference = "gauge" (applied second) every
 *     absolute pressure without a gauge or absolute mark of its own is gauge;
 *   - an enum is one of its names, as a string;
 *   - a table is [[x, y], ...]: 1 to PNEU_TABLE_MAX pairs, x [m] strictly increasing, y in the
 *     entry's unit (numbers in SI, or unit strings like the reals);
 *   - "netlist": the components of the gas network, "groups": named parameter groups its
 *     components share (src/io/config_netlist.c, docs/parameters.md);
 *   - comments: any key starting with "_" (any value, at any level), "$comment" (a string, at
 *     any level) and a top-level "description" (a string) are ignored.
 * Everything else is an error: unknown keys (also dotted keys like "cylinder.bore" at the top
 * level: nest objects instead), duplicate keys, wrong JSON types, non-finite or out-of-range
 * values, unknown or wrong-dimension units, unknown enum names, malformed tables, an empty file,
 * a byte order mark, a top level that is not an object, and a text that would cost more to
 * parse than a parameter file can need (src/io/config.h: size, nesting, number of values).
 *
 * Messages are one line, "FILE:LINE:COL: KEY: what is wrong" (src/io/config_msg.c); jansson
 * keeps no positions, so they come from a scanner over the raw text (src/io/jsonpos.c).
 *
 * Loading is all-or-nothing: p is only changed when the whole file loaded and validated.
 */
#define _POSIX_C_SOURCE 200809L

#include <errno.h>
#include <jansson.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "circuit/types.h"
#include "io/config.h"
#include "io/jsonpos.h"
#include "io/textfile.h"


/* The file's carriage.KEY and brake.KEY (the groups of the article's body and brake), and its
 * PREFIX.NAME.KEY (valve.supply.d: the group of the component NAME), when no component reads
 * them: the netlist's bodies (brakes, component NAME) carry their own parameters (types.c,
 * pneu_param_alias). Never ignored: an error at the key naming the instance's key instead.
 * prefix: the path of obj ("" at the top). */
static pneu_status unread_groups(const pneu_loader *ld, const json_t *obj, const char *prefix) {
  const char *m;
  const json_t *w;
  json_object_foreach((json_t *)obj, m, w) {
    char key[160];
    int inst = -1;
    const char *rest = NULL;
    if (prefix[0]) {
      snprintf(key, sizeof key, "%s.%s", prefix, m);
    } else {
      if (!json_is_object(w) || !pneu_cfg_is_section(m)) continue;
      snprintf(key, sizeof key, "%s", m);
    }
    if (json_is_object(w)) { /* a section or a group: its keys */
      const pneu_status st = unread_groups(ld, w, key);
      if (st != PNEU_OK) return st;
      continue;
    }
    const int n = pneu_param_find(key) ? pneu_param_alias(ld->p, key, &inst, &rest) : -1;
    const pneu_component_def *c = n >= 1 ? &ld->p->netlist.c[inst] : NULL;
    const int glen = rest ? (int)(rest - key - 1) : 0; /* the group: key before ".KEY" */
    if (n == 1)
      return pneu_cfg_fail(ld, PNEU_ECONSIST, NULL, key,
                           "no component reads the group %.*s: the netlist's %s \"%s\" carries "
                           "its own parameters (give it there: netlist.%s.params.%s)", glen, key,
                           c->type, c->name, c->name, rest);
    if (n > 1)
      return pneu_cfg_fail(ld, PNEU_ECONSIST, NULL, key,
                           "no component reads the group %.*s: the netlist's %d components of "
                           "type %s carry their own parameters (give it to each: "
                           "netlist.NAME.params.%s)", glen, key, n, c->type, rest);
  }
  return PNEU_OK;
}

/* Apply every member of obj, whose key path is prefix ("" at the top). */
static pneu_status walk(const pneu_loader *ld, const json_t *obj, const char *prefix) {
  const char *k;
  const json_t *v;
  size_t plen = strlen(prefix);
  json_object_foreach((json_t *)obj, k, v) {
    char *path = malloc(plen + strlen(k) + 2);
    if (!path) return pneu_error_set(ld->err, PNEU_ENOMEM, "%s: out of memory", ld->name);
    sprintf(path, "%s%s%s", prefix, *prefix ? "." : "", k);
    const pneu_param_info *in = strchr(k, '.') || !*k ? NULL : pneu_param_find(path);
    pneu_status st = PNEU_OK;
    if (in) {
      st = pneu_cfg_apply(ld, in, v);
    } else if (!*prefix && strcmp(k, "netlist") == 0) {
      /* after every other section: an instance's own values start from the drive's (gas.*) */
    } else if (!*prefix && strcmp(k, "groups") == 0) {
      st = pneu_cfg_groups(ld, v); /* config_netlist.c; applied by the instances that name them */
    } else if (*k && !strchr(k, '.') && pneu_cfg_old_group(path)) {
      if (!json_is_object(v)) /* applied to its instances after the netlist (config_netlist.c) */
        st = pneu_cfg_fail(ld, PNEU_ETYPE, NULL, path,
                           "expected an object (a section of parameters), got %s",
                           pneu_cfg_json_kind(v));
    } else if (*k && !strchr(k, '.') && pneu_cfg_is_section(path)) {
      if (!json_is_object(v))
        st = pneu_cfg_fail(ld, PNEU_ETYPE, NULL, path,
                           "expected an object (a section of parameters), got %s",
                           pneu_cfg_json_kind(v));
      else
        st = walk(ld, v, path);
    } else if (k[0] == '_') {
      /* a comment */
    } else if (strcmp(k, "$comment") == 0 || (!*prefix && strcmp(k, "description") == 0)) {
      if (!json_is_string(v))
        st = pneu_cfg_fail(ld, PNEU_ETYPE, NULL, path, "a comment must be a string, got %s",
                           pneu_cfg_json_kind(v));
    } else {
      st = pneu_cfg_unknown_key(ld, path, k);
    }
    free(path);
    if (st != PNEU_OK) return st;
  }
  return PNEU_OK;
}

/* ------------------------------------------------------------------------------------------ */
/* Loading                                                                                     */

/* The duplicate key jansson stopped after (at byte `at`), with where it was first given. */
static pneu_status duplicate_key(const pneu_loader *ld, const json_error_t *je) {
  char body[PNEU_ERROR_MAX], last_e[256], path_e[256];
  size_t off = 0, off1;
  char *path = je->position > 0
                   ? pneu_json_last_before(ld->text, ld->len, (size_t)je->position, &off)
                   : NULL;
  if (!path) {
    snprintf(body, sizeof body, "duplicate key: %s", je->text);
    return pneu_cfg_emit(ld, PNEU_EKEY, je->line > 0 ? je->line : 1,
                         je->column > 0 ? je->column : 1, NULL, body);
  }
  int line, col, l1, c1;
  pneu_json_linecol(ld->text, ld->len, off, &line, &col);
  const char *last = strrchr(path, '.');
  last = last ? last + 1 : path;
  pneu_text_escape(last, strlen(last), last_e, 200);
  pneu_text_escape(path, strlen(path), path_e, 200);
  if (pneu_json_find(ld->text, ld->len, path, &off1) && off1 < off) {
    pneu_json_linecol(ld->text, ld->len, off1, &l1, &c1);
    snprintf(body, sizeof body, "duplicate key \"%s\" (%s is first given at %d:%d)", last_e,
             path_e, l1, c1);
  } else {
    snprintf(body, sizeof body, "duplicate key \"%s\"", last_e);
  }
  free(path);
  return pneu_cfg_emit(ld, PNEU_EKEY, line, col, NULL, body);
}

/* A text whose parse would cost more than a parameter file can need: too deep or too many
 * values (jansson's memory grows with their number). */
static pneu_status too_costly(const pneu_loader *ld) {
  size_t off = 0;
  int line, col;
  char body[200];
  switch (pneu_json_bound(ld->text, ld->len, PNEU_PARAMS_DEPTH_MAX, PNEU_PARAMS_VALUES_MAX,
                          &off)) {
    case PNEU_JSON_FITS: return PNEU_OK;
    case PNEU_JSON_TOO_DEEP:
      snprintf(body, sizeof body,
               "nested deeper than %d levels; a parameter file needs no more than a few",
               PNEU_PARAMS_DEPTH_MAX);
      break;
    case PNEU_JSON_TOO_MANY:
      snprintf(body, sizeof body,
               "more than %d values; a parameter file needs a few hundred (is this one?)",
               PNEU_PARAMS_VALUES_MAX);
      break;
  }
  pneu_json_linecol(ld->text, ld->len, off, &line, &col);
  return pneu_cfg_emit(ld, PNEU_ELIMIT, line, col, NULL, body);
}

pneu_status pneu_params_load_string(pneu_params *p, const char *text, size_t len,
                                    const char *name, pneu_error *err) {
  pneu_error_clear(err);
  if (!name) name = "<string>";
  if (!p || (!text && len))
    return pneu_error_set(err, PNEU_EINVAL, "%s: no parameters or no text to load", name);
  pneu_loader ld = {name, text ? text : "", len, NULL, err, NULL, NULL, NULL};

  size_t first = 0;
  while (first < len && pneu_json_is_ws(text[first])) ++first;
  if (first == len)
    return pneu_cfg_emit(&ld, PNEU_EPARSE, 1, 1, NULL,
                         len ? "the file holds only white space; expected a JSON object of "
                               "parameters"
                             : "empty file; expected a JSON object of parameters");
  if (len >= 3 && (unsigned char)text[0] == 0xEF && (unsigned char)text[1] == 0xBB &&
      (unsigned char)text[2] == 0xBF)
    return pneu_cfg_emit(&ld, PNEU_EPARSE, 1, 1, NULL,
                         "the file starts with a UTF-8 byte order mark (BOM); save it as UTF-8 "
                         "without BOM");
  if (len >= PNEU_PARAMS_FILE_MAX)
    return pneu_cfg_emit(&ld, PNEU_ELIMIT, 0, 0, NULL,
                         "larger than " PNEU_PARAMS_FILE_MAX_TEXT "; not a parameter file");
  pneu_status st = too_costly(&ld);
  if (st != PNEU_OK) return st;

  json_error_t je;
  json_t *root = json_loadb(text, len, JSON_REJECT_DUPLICATES | JSON_DECODE_ANY, &je);
  if (!root) {
    char body[PNEU_ERROR_MAX];
    if (json_error_code(&je) == json_error_duplicate_key) return duplicate_key(&ld, &je);
    snprintf(body, sizeof body, "invalid JSON: %s", je.text);
    return pneu_cfg_emit(&ld, PNEU_EPARSE, je.line > 0 ? je.line : 1,
                         je.column > 0 ? je.column : 1, NULL, body);
  }
  if (!json_is_object(root)) {
    int line, col;
    char body[160];
    pneu_json_linecol(text, len, first, &line, &col);
    snprintf(body, sizeof body,
             "expected a JSON object {...} of parameters at the top level, got %s",
             pneu_cfg_json_kind(root));
    json_decref(root);
    return pneu_cfg_emit(&ld, PNEU_ETYPE, line, col, NULL, body);
  }

  pneu_params work = *p;
  ld.p = &work;
  /* gas.p_atm first: "... gauge" values anywhere in the file are relative to it. */
  const json_t *gas = json_object_get(root, "gas");
  const json_t *patm = json_is_object(gas) ? json_object_get(gas, "p_atm") : NULL;
  const pneu_param_info *patm_info = pneu_param_find("gas.p_atm");
  if (patm && patm_info) st = pneu_cfg_apply(&ld, patm_info, patm);
  /* sim.pressure_reference next: it says how every pressure after it is read. */
  const json_t *sim = json_object_get(root, "sim");
  const json_t *ref = json_is_object(sim) ? json_object_get(sim, "pressure_reference") : NULL;
  const pneu_param_info *ref_info = pneu_param_find("sim.pressure_reference");
  if (st == PNEU_OK && ref && ref_info) st = pneu_cfg_apply(&ld, ref_info, ref);
  ld.groups = json_object_get(root, "groups"); /* before the netlist, wherever it stands */
  if (st == PNEU_OK) st = walk(&ld, root, "");
  const json_t *netlist = json_object_get(root, "netlist");
  if (st == PNEU_OK && netlist) st = pneu_cfg_netlist(&ld, netlist);
  if (st == PNEU_OK) st = pneu_cfg_old_groups(&ld, root); /* valve.muffler1 ... on their users */
  if (st == PNEU_OK) st = unread_groups(&ld, root, "");
  json_decref(root);
  if (st != PNEU_OK) return st;

  st = pneu_cfg_netlist_check(&ld);
  if (st != PNEU_OK) return st;
  pneu_error verr;
  pneu_error_clear(&verr);
  st = pneu_params_validate(&work, &verr);
  if (st != PNEU_OK) {
    int line = 0, col = 0; /* at the first key the validator names that the file gives */
    for (char *k = verr.key, *e; *k && line == 0; k = *e ? e + 1 : e) {
      e = k + strcspn(k, ",");
      char c = *e;
      *e = '\0';
      char at[160];
      if (!pneu_json_locate(text, len, pneu_cfg_netlist_path(&work, k, at, sizeof at), &line,
                            &col))
        line = 0;
      *e = c;
    }
    pneu_cfg_emit(&ld, st, line, col, NULL, verr.message);
    pneu_error_set_key(err, verr.key);
    return st;
  }
  *p = work;
  pneu_error_clear(err);
  return PNEU_OK;
}

pneu_status pneu_params_load_file(pneu_params *p, const char *path, pneu_error *err) {
  pneu_error_clear(err);
  if (!p || !path) return pneu_error_set(err, PNEU_EINVAL, "no parameters or no file to load");
  char *buf, name[512];
  size_t len;
  int e;
  pneu_text_escape(path, strlen(path), name, sizeof name);
  switch (pneu_text_read(path, PNEU_PARAMS_FILE_MAX, &buf, &len, &e)) {
    case PNEU_TEXT_OK: break;
    case PNEU_TEXT_OPEN:
      return pneu_error_set(err, PNEU_EIO, "%s: cannot open: %s", name, strerror(e));
    case PNEU_TEXT_READ:
      return pneu_error_set(err, PNEU_EIO, "%s: read error: %s", name, strerror(e));
    case PNEU_TEXT_NOTREG:
      return pneu_error_set(err, PNEU_EIO, "%s: cannot read: it is %s, not a regular file", name,
                            pneu_text_kind(e));
    case PNEU_TEXT_TOOBIG:
      return pneu_error_set(err, PNEU_ELIMIT, "%s: larger than " PNEU_PARAMS_FILE_MAX_TEXT
                            "; not a parameter file", name);
    default: return pneu_error_set(err, PNEU_ENOMEM, "%s: out of memory", name);
  }
  pneu_status st = pneu_params_load_string(p, buf, len, path, err);
  free(buf);
  return st;
}
