/*
 * --set key.path=value (include/pneudrive/io.h): the value as in a file (a number, "40 mm", an
 * enum name, a JSON table), or bare text such as 40 mm or circuit taken as a string.
 */
#include <jansson.h>
#include <stdio.h>
#include <string.h>

#include "circuit/types.h"
#include "io/config.h"
#include "io/jsonpos.h"

#define KEY_CAP 512

/* netlist.NAME.KEY (or netlist.NAME.params.KEY): KEY of the fragment of component NAME's
 * type, as an entry of the table (*out, its key in buf). A component that used a parameter
 * group gets its own parameters first, a copy of the group (so only KEY changes). */
static pneu_status own_param(const pneu_loader *ld, const char *key, pneu_param_info *out,
                             char *buf, size_t n) {
  pneu_params *p = ld->p;
  const char *k;
  const int i = pneu_comp_instance_of(&p->netlist, key, &k);
  if (i < 0)
    return pneu_cfg_fail(ld, PNEU_EKEY, NULL, key,
                         "no component of that name in the file's netlist%s",
                         p->netlist.n ? "" : " (it has none of its own: the reference netlist's "
                                             "parameters are valve.NAME.*)");
  pneu_component_def *c = &p->netlist.c[i];
  const pneu_comp_type *t = pneu_comp_type_find(c->type);
  const pneu_param_info *f = t ? pneu_comp_frag_find(t, k) : NULL;
  if (!f) {
    char known[512];
    if (!t || !t->frag)
      return pneu_cfg_fail(ld, PNEU_EKEY, NULL, key,
                           "a %s carries no parameters of its own (only %s)", c->type,
                           pneu_comp_own_types(known, sizeof known));
    return pneu_cfg_fail(ld, PNEU_EKEY, NULL, key, "unknown key of a %s (known: %s)", c->type,
                         pneu_comp_frag_keys(t, known, sizeof known));
  }
  if (!c->own) {
    size_t off;
    char group[64];
    const int has = pneu_comp_group_offset(t, pneu_comp_group(t, c, group, sizeof group), &off);
    pneu_comp_own_init(t, p, i, has ? (const char *)p + off : NULL);
  }
  pneu_comp_own_info(p, i, f, "", buf, n, out);
  return PNEU_OK;
}

/* --set GROUP.KEY=VALUE of an old group (valve.muffler1, no field of pneu_params any more): KEY
 * of every component of the file's netlist that uses the group, as netlist.NAME.KEY. */
static pneu_status old_group_set(pneu_params *p, const char *group, const char *k,
                                 const char *value, const pneu_loader *ld) {
  int users = 0;
  for (int i = 0; i < p->netlist.n; ++i) {
    const pneu_comp_type *t = pneu_comp_type_find(p->netlist.c[i].type);
    char g[64], set[KEY_CAP + 256];
    if (!t || !t->frag || strcmp(pneu_comp_group(t, &p->netlist.c[i], g, sizeof g), group) != 0)
      continue;
    snprintf(set, sizeof set, "netlist.%s.%s=%.200s", p->netlist.c[i].name, k, value);
    const pneu_status st = pneu_params_set(p, set, ld->err);
    if (st != PNEU_OK) return st;
    ++users;
  }
  if (users == 0) {
    char key[KEY_CAP];
    snprintf(key, sizeof key, "%s.%s", group, k);
    return pneu_cfg_fail(ld, PNEU_EKEY, NULL, key, "no component of the file's netlist uses the "
                         "group %s (a group of the instances that use it; set "
                         "netlist.NAME.KEY)", group);
  }
  return PNEU_OK;
}

pneu_status pneu_params_set(pneu_params *p, const char *assignment, pneu_error *err) {
  pneu_error_clear(err);
  if (!p || !assignment) return pneu_error_set(err, PNEU_EINVAL, "--set: no parameters or no assignment");
  pneu_loader ld = {NULL, NULL, 0, p, err, NULL, NULL, NULL};
  const char *eq = strchr(assignment, '=');
  if (!eq) return pneu_cfg_emit(&ld, PNEU_EINVAL, 0, 0, assignment, "expected key.path=value");
  const char *kb = assignment, *ke = eq;
  while (kb < ke && pneu_json_is_ws(*kb)) ++kb;
  while (ke > kb && pneu_json_is_ws(ke[-1])) --ke;
  char key[KEY_CAP];
  if (ke == kb)
    return pneu_cfg_emit(&ld, PNEU_EINVAL, 0, 0, assignment, "expected key.path=value with a key");
  if ((size_t)(ke - kb) >= sizeof key)
    return pneu_cfg_emit(&ld, PNEU_EKEY, 0, 0, assignment, "unknown key");
  memcpy(key, kb, (size_t)(ke - kb));
  key[ke - kb] = '\0';

  const pneu_param_info *in = pneu_param_find(key);
  pneu_param_info own;
  char own_key[KEY_CAP];
  int inst = -1;
  const char *rest = NULL;
  const int alias = in ? pneu_param_alias(p, key, &inst, &rest) : -1;
  if (alias > 1) /* carriage.KEY, brake.KEY: no component reads the group, several own theirs */
    return pneu_cfg_fail(&ld, PNEU_EKEY, NULL, key,
                         "no component reads the group %.*s: the netlist's %d components of "
                         "type %s carry their own parameters (set netlist.NAME.%s, e.g. "
                         "netlist.%s.%s)",
                         (int)(rest - key - 1), key, alias, p->netlist.c[inst].type, rest,
                         p->netlist.c[inst].name, rest);
  if (alias == 1) { /* the old name of the one body's (brake's) own parameter: it reaches it */
    char alias_key[KEY_CAP];
    snprintf(alias_key, sizeof alias_key, "netlist.%s.%s", p->netlist.c[inst].name, rest);
    pneu_status st = own_param(&ld, alias_key, &own, own_key, sizeof own_key);
    if (st != PNEU_OK) return st;
    in = &own;
  }
  if (!in && strncmp(key, "netlist.", 8) == 0) {
    pneu_status st = own_param(&ld, key, &own, own_key, sizeof own_key);
    if (st != PNEU_OK) return st;
    in = &own;
  }
  for (const char *d = strchr(key, '.'); !in && d; d = strchr(d + 1, '.')) { /* an old group */
    char group[64];
    if ((size_t)(d - key) >= sizeof group) break;
    snprintf(group, sizeof group, "%.*s", (int)(d - key), key);
    if (pneu_cfg_old_group(group)) return old_group_set(p, group, d + 1, eq + 1, &ld);
  }
  if (!in) {
    if (pneu_cfg_is_section(key))
      return pneu_cfg_fail(&ld, PNEU_EKEY, NULL, key,
                  "is a section, not a parameter; set one of its keys, e.g. %s.<name>", key);
    char hint[KEY_CAP + 32];
    pneu_cfg_suggest(key, hint, sizeof hint);
    return pneu_cfg_fail(&ld, PNEU_EKEY, NULL, key, "unknown key%s", hint);
  }

  const char *vb = eq + 1, *ve = eq + strlen(eq);
  while (vb < ve && pneu_json_is_ws(*vb)) ++vb;
  while (ve > vb && pneu_json_is_ws(ve[-1])) --ve;
  if (vb == ve) return pneu_cfg_fail(&ld, PNEU_EPARSE, NULL, key, "empty value");

  json_error_t je;
  json_t *v = json_loadb(vb, (size_t)(ve - vb), JSON_DECODE_ANY | JSON_REJECT_DUPLICATES, &je);
  if (!v) {
    if (in->kind == PNEU_PARAM_TABLE)
      return pneu_cfg_fail(&ld, PNEU_EPARSE, NULL, key, "not a JSON table [[x, y], ...] (column %d: %s)",
                  je.column, je.text);
    /* Bare text such as 40 mm or circuit; 'single quotes' are removed. */
    if (ve - vb >= 2 && *vb == '\'' && ve[-1] == '\'') ++vb, --ve;
    v = json_stringn(vb, (size_t)(ve - vb));
    if (!v) return pneu_cfg_fail(&ld, PNEU_EPARSE, NULL, key, "the value is not valid UTF-8 text");
  }
  pneu_status st = pneu_cfg_apply(&ld, in, v);
  json_decref(v);
  if (st == PNEU_OK) pneu_error_clear(err);
  return st;
}

