/*
 * The "netlist" section of a parameter file (docs/extending.md): the components of the gas
 * network and how their ports are joined, by name. An array of objects, one per component:
 *   {"name": "left", "type": "chamber", "volume": "cylinder.side1"}
 *   {"name": "supply", "type": "restriction", "a": "mains", "b": "left", "open": "V2.supply"}
 *   {"name": "dr2", "type": "check_throttle", "a": "right", "b": "E2"}
 * Members: name, type (chamber, restriction, muffler, check_throttle, line, body, brake,
 * reservoir, atmosphere); a chamber's volume (a volume law or the key of a volume parameter); a
 * restriction's a, b (a chamber, a line or a reservoir), open (an opening source, default:
 * open) and params (its parameter group, default valve.NAME; or an object: its own parameters,
 * keys of its type's fragment, with an optional "group"; or the name of a group of the file's
 * top-level "groups": {NAME: {...}}, which several components share, each with its own copy;
 * a reservoir's p and T).
 *   {"name": "P3bar", "type": "reservoir", "params": {"p": "3 bar"}}
 * A netlist that joins a reservoir of the article's drive without declaring it gets it, first,
 * before it is checked, and the article's parts it never declares (the compatibility rule:
 * the names are data, data/netlist/NAME.json, read by reference.c; src/circuit/reservoir.c,
 * sources.c).
 * This file reads the section into pneu_params.netlist with the position of every component;
 * the rules (names, types, ports, volumes, sources) are checked by pneu_netlist_check
 * (src/circuit/netbuild.c), located here by pneu_cfg_netlist_check.
 */
#include <stdio.h>
#include <string.h>

#include "circuit/netlist.h"
#include "circuit/signals.h"
#include "circuit/sources.h"
#include "circuit/types.h"
#include "io/config.h"
#include "io/jsonpos.h"

static const char *const members =
    "name, type, volume, a, b, open, params, in, outputs, steps, transitions";

/* Copy string member `key` of component i into buf (size n); "" if absent. */
static pneu_status member(const pneu_loader *ld, const json_t *obj, int i, const char *key,
                          char *buf, size_t n, int *line, int *col) {
  const json_t *v = json_object_get(obj, key);
  char at[64];
  snprintf(at, sizeof at, "netlist[%d].%s", i, key);
  buf[0] = '\0';
  if (line) *line = *col = 0;
  if (!v) return PNEU_OK;
  const char *comp = json_string_value(json_object_get(obj, "name"));
  if (json_is_array(v) && (strcmp(key, "a") == 0 || strcmp(key, "b") == 0)) {
    char k[64];
    snprintf(k, sizeof k, "netlist.%.24s.%s", comp ? comp : "?", key);
    return pneu_cfg_fail(ld, PNEU_ECONSIST, at, k,
                         "port joined to %zu things; a gas port of a restriction takes one "
                         "chamber or reservoir (join more restrictions to a chamber instead)",
                         json_array_size(v));
  }
  if (!json_is_string(v))
    return pneu_cfg_fail(ld, PNEU_ETYPE, at, at, "expected a string, got %s", pneu_cfg_json_kind(v));
  const char *s = json_string_value(v);
  if (strlen(s) >= n)
    return pneu_cfg_fail(ld, PNEU_ERANGE, at, at, "longer than %zu characters", n - 1);
  if (!*s) return pneu_cfg_fail(ld, PNEU_EPARSE, at, at, "empty string");
  memcpy(buf, s, strlen(s) + 1);
  if (line && ld->text) (void)pneu_json_locate(ld->text, ld->len, at, line, col);
  return PNEU_OK;
}

/* The names of the file's groups, ", "-separated, into buf (size n); returns buf. */
static const char *group_names(const pneu_loader *ld, char *buf, size_t n) {
  size_t len = 0;
  const char *k;
  const json_t *g;
  if (n) buf[0] = '\0';
  json_object_foreach((json_t *)ld->groups, k, g) {
    if (k[0] == '_' || len >= n) continue;
    const int w = snprintf(buf + len, n - len, "%s%s", len ? ", " : "", k);
    if (w < 0) break;
    len += (size_t)w;
  }
  return buf[0] ? buf : "none";
}

pneu_status pneu_cfg_groups(const pneu_loader *ld, const json_t *v) {
  if (!json_is_object(v))
    return pneu_cfg_fail(ld, PNEU_ETYPE, NULL, "groups",
                         "expected an object of named parameter groups {\"NAME\": {\"KEY\": "
                         "VALUE, ...}, ...}, got %s", pneu_cfg_json_kind(v));
  const char *k;
  const json_t *g;
  json_object_foreach((json_t *)v, k, g) {
    if (k[0] == '_') continue;
    char at[96];
    snprintf(at, sizeof at, "groups.%.60s", k);
    if (!*k || strchr(k, '.') || strchr(k, '[') || strlen(k) >= PNEU_NETLIST_NAME)
      return pneu_cfg_fail(ld, PNEU_EKEY, at, at, "a group's name is a word of at most %d "
                           "characters without '.' or '['", PNEU_NETLIST_NAME - 1);
    if (pneu_cfg_is_section(k))
      return pneu_cfg_fail(ld, PNEU_EKEY, at, at, "the name of a section of the parameter table "
                           "(%s.*); name the group otherwise", k);
    if (!json_is_object(g))
      return pneu_cfg_fail(ld, PNEU_ETYPE, at, at, "expected a group of parameters {\"KEY\": "
                           "VALUE, ...} (the keys of the types that use it), got %s",
                           pneu_cfg_json_kind(g));
  }
  return PNEU_OK; /* its keys are checked by each instance that uses it, against its type */
}

/* Apply the members of obj to component i's own parameters (type t): an instance's inline
 * "params" (group NULL; path "netlist[i].params") or a group (path "groups.NAME" of the file's
 * groups, or an old group "valve.muffler1"), values in datasheet units as anywhere in the
 * file. */
static pneu_status apply_own(const pneu_loader *ld, const pneu_comp_type *t, int i,
                             const json_t *obj, const char *path, const char *group,
                             const char *base) {
  const pneu_component_def *c = &ld->p->netlist.c[i];
  char at[160], key[160], gkey[160], known[512];
  const char *k;
  const json_t *mv;
  json_object_foreach((json_t *)obj, k, mv) {
    if (k[0] == '_' || (!group && strcmp(k, "group") == 0)) continue;
    snprintf(at, sizeof at, "%s.%.60s", path, k);
    if (group) snprintf(gkey, sizeof gkey, "%s.%.60s", path, k);
    /* an old group nests its parts as the table's sections do: valve.dr1.throttle.d */
    const char *rel = group ? gkey + strlen(base) + 1 : k;
    const pneu_param_info *f = pneu_comp_frag_find(t, rel);
    if (!f && group && json_is_object(mv) && strcmp(group, base) == 0 && strcmp(path, base) == 0) {
      char sub[160];
      snprintf(sub, sizeof sub, "%s", at);
      pneu_status st = PNEU_OK;
      const char *k2;
      const json_t *v2;
      json_object_foreach((json_t *)mv, k2, v2) { /* one level: the part's keys */
        if (k2[0] == '_') continue;
        json_t *one = json_object();
        if (!one || json_object_set(one, k2, (json_t *)v2) != 0) {
          json_decref(one);
          return pneu_error_set(ld->err, PNEU_ENOMEM, "out of memory");
        }
        st = apply_own(ld, t, i, one, sub, group, base);
        json_decref(one);
        if (st != PNEU_OK) return st;
      }
      continue;
    }
    if (!f) {
      if (group)
        return pneu_cfg_fail(ld, PNEU_EKEY, at, gkey, "unknown key of a %s (netlist.%s uses the "
                             "group; known: %s)", c->type, c->name,
                             pneu_comp_frag_keys(t, known, sizeof known));
      snprintf(key, sizeof key, "netlist.%s.params.%.60s", c->name, k);
      return pneu_cfg_fail(ld, PNEU_EKEY, at, key, "unknown key of a %s (known: %s)", c->type,
                           pneu_comp_frag_keys(t, known, sizeof known));
    }
    pneu_param_info in;
    pneu_comp_own_info(ld->p, i, f, "params.", key, sizeof key, &in);
    if (group) in.key = gkey; /* its messages name the group's key */
    pneu_loader l = *ld;
    l.alias_key = in.key;
    l.alias_at = at;
    const pneu_status st = pneu_cfg_apply(&l, &in, mv);
    if (st != PNEU_OK) return st;
  }
  return PNEU_OK;
}

/* Component i's own parameters: its type's fragment's defaults, then the file's group `group`
 * (NULL: none; at `gat`, where the instance names it), then the instance's inline object
 * (NULL: none). */
static pneu_status own_params(const pneu_loader *ld, const json_t *obj, const char *group,
                              const char *gat, int i) {
  pneu_component_def *c = &ld->p->netlist.c[i];
  const pneu_comp_type *t = pneu_comp_type_find(c->type);
  char at[96], key[128], known[512];
  snprintf(at, sizeof at, "netlist[%d].params", i);
  snprintf(key, sizeof key, "netlist.%s.params", c->name);
  if (!t) {
    snprintf(at, sizeof at, "netlist[%d].type", i);
    snprintf(key, sizeof key, "netlist.%s.type", c->name);
    return pneu_cfg_fail(ld, PNEU_EKEY, at, key, "unknown component type \"%s\" (known: %s)",
                         c->type, pneu_comp_type_names(known, sizeof known));
  }
  if (!t->frag)
    return pneu_cfg_fail(ld, PNEU_ETYPE, at, key,
                         "a %s takes the name of a parameter group, not %s (inline "
                         "parameters: %s)", c->type, group ? "a group of the file" : "an object",
                         pneu_comp_own_types(known, sizeof known));
  const json_t *g = group && ld->groups ? json_object_get(ld->groups, group) : NULL;
  if (group && !json_is_object(g)) {
    char names[256];
    return pneu_cfg_fail(ld, PNEU_EKEY, gat, key, "no group \"%.40s\" in the file's \"groups\" "
                         "(it has: %s)", group, group_names(ld, names, sizeof names));
  }
  pneu_comp_own_init(t, ld->p, i, NULL);
  char gpath[96];
  snprintf(gpath, sizeof gpath, "groups.%s", group ? group : "");
  pneu_status st = g ? apply_own(ld, t, i, g, gpath, group, gpath) : PNEU_OK;
  if (st == PNEU_OK && obj) st = apply_own(ld, t, i, obj, at, NULL, at);
  return st;
}

int pneu_cfg_old_group(const char *path) {
  return pneu_param_group_compat(path) && !pneu_cfg_is_section(path);
}

pneu_status pneu_cfg_old_groups(const pneu_loader *ld, const json_t *root) {
  pneu_netlist_def *d = &ld->p->netlist;
  for (int i = 0; i < d->n; ++i) {
    const pneu_comp_type *t = pneu_comp_type_find(d->c[i].type);
    char group[64], sec[64];
    if (!t || !t->frag || d->c[i].own) continue;
    (void)pneu_comp_group(t, &d->c[i], group, sizeof group);
    if (!pneu_cfg_old_group(group)) continue;
    const char *dot = strchr(group, '.');
    snprintf(sec, sizeof sec, "%.*s", (int)(dot - group), group);
    const json_t *obj = json_object_get(json_object_get(root, sec), dot + 1);
    pneu_comp_own_init(t, ld->p, i, NULL); /* the fragment's defaults: the old group's */
    if (json_is_object(obj)) {
      const pneu_status st = apply_own(ld, t, i, obj, group, group, group);
      if (st != PNEU_OK) return st;
    }
  }
  return PNEU_OK;
}

/* Component i's "params" member: an object (its own parameters, with an optional "group": the
 * name of a group of the file's "groups"), or a string: a group of the file, else a parameter
 * group of the table (c->params, as before). */
static pneu_status params_member(const pneu_loader *ld, const json_t *o, int i, int *pl, int *pc) {
  pneu_component_def *c = &ld->p->netlist.c[i];
  const json_t *pv = json_object_get(o, "params");
  char at[64];
  if (json_is_object(pv)) {
    const json_t *gv = json_object_get(pv, "group");
    snprintf(at, sizeof at, "netlist[%d].params.group", i);
    char key[64];
    snprintf(key, sizeof key, "netlist.%s.params.group", c->name);
    if (gv && !json_is_string(gv))
      return pneu_cfg_fail(ld, PNEU_ETYPE, at, key, "expected the name of a group of the file's "
                           "\"groups\", got %s", pneu_cfg_json_kind(gv));
    return own_params(ld, pv, gv ? json_string_value(gv) : NULL, at, i);
  }
  pneu_status st = member(ld, o, i, "params", c->params, sizeof c->params, pl, pc);
  if (st != PNEU_OK || !c->params[0]) return st;
  snprintf(at, sizeof at, "netlist[%d].params", i);
  if (ld->groups && json_object_get(ld->groups, c->params))
    return own_params(ld, NULL, c->params, at, i);
  if (!strchr(c->params, '.') && !pneu_cfg_is_section(c->params)) { /* neither kind */
    char key[64], names[256];
    snprintf(key, sizeof key, "netlist.%s.params", c->name);
    return pneu_cfg_fail(ld, PNEU_EKEY, at, key, "no group \"%s\": not one of the file's "
                         "\"groups\" (it has: %s) nor of the parameter table", c->params,
                         ld->groups ? group_names(ld, names, sizeof names) : "none");
  }
  return PNEU_OK;
}

/* Component i's "in" member: its type's signal inputs bound to signals, {"INPUT": "SRC.OUT",
 * ...}, or one name for its first input (signals.h). The signals are checked with the netlist
 * (pneu_signals_check); the inputs' names here. */
static pneu_status in_member(const pneu_loader *ld, const json_t *o, int i) {
  const json_t *v = json_object_get(o, "in");
  pneu_component_def *c = &ld->p->netlist.c[i];
  if (!v) return PNEU_OK;
  char at[64], key[96];
  snprintf(at, sizeof at, "netlist[%d].in", i);
  snprintf(key, sizeof key, "netlist.%.24s.in", c->name);
  if (ld->text) (void)pneu_json_locate(ld->text, ld->len, at, &c->in_line, &c->in_col);
  const pneu_comp_type *t = pneu_comp_type_find(c->type);
  const char *const *in = t && t->signal ? t->signal->inputs : NULL;
  if (!in || !in[0])
    return pneu_cfg_fail(ld, PNEU_EKEY, at, key, "a %s reads no signals (\"in\" binds a "
                         "part's inputs, e.g. a valve's solenoids)", c->type);
  if (json_is_string(v)) {
    const char *s = json_string_value(v);
    if (!*s || strlen(s) >= sizeof c->in[0])
      return pneu_cfg_fail(ld, PNEU_ERANGE, at, key, "a signal's name \"SOURCE.OUTPUT\" of 1 "
                           "to %zu characters", sizeof c->in[0] - 1);
    memcpy(c->in[0], s, strlen(s) + 1);
    return PNEU_OK;
  }
  if (!json_is_object(v))
    return pneu_cfg_fail(ld, PNEU_ETYPE, at, key, "expected {\"INPUT\": \"SOURCE.OUTPUT\", "
                         "...} or a signal's name, got %s", pneu_cfg_json_kind(v));
  const char *k;
  const json_t *sv;
  json_object_foreach((json_t *)v, k, sv) {
    if (k[0] == '_') continue;
    char kat[160], kkey[160];
    snprintf(kat, sizeof kat, "%s.%.40s", at, k);
    snprintf(kkey, sizeof kkey, "%s.%.40s", key, k);
    const int idx = pneu_signal_input_index(t, k);
    if (idx < 0) {
      char names[256];
      size_t len = 0;
      names[0] = '\0';
      for (int j = 0; in[j] && j < PNEU_COMP_INPUTS && len < sizeof names; ++j)
        len += (size_t)snprintf(names + len, sizeof names - len, "%s%s", j ? ", " : "", in[j]);
      return pneu_cfg_fail(ld, PNEU_EKEY, kat, kkey, "a %s has no input \"%s\" (known: %s)",
                           c->type, k, names);
    }
    const char *s = json_string_value(sv);
    if (!s || !*s || strlen(s) >= sizeof c->in[0])
      return pneu_cfg_fail(ld, PNEU_ETYPE, kat, kkey, "expected a signal's name "
                           "\"SOURCE.OUTPUT\" of 1 to %zu characters", sizeof c->in[0] - 1);
    memcpy(c->in[idx], s, strlen(s) + 1);
  }
  return PNEU_OK;
}

pneu_status pneu_cfg_netlist_read(const pneu_loader *ld, const json_t *v) {
  if (!json_is_array(v))
    return pneu_cfg_fail(ld, PNEU_ETYPE, NULL, "netlist",
                         "expected an array of components [{\"name\": ..., \"type\": ...}, ...], "
                         "got %s", pneu_cfg_json_kind(v));
  const size_t n = json_array_size(v);
  if (n == 0)
    return pneu_cfg_fail(ld, PNEU_EPARSE, NULL, "netlist",
                         "empty; leave the section out for the reference netlist of control.level");
  if (n > PNEU_NETLIST_MAX)
    return pneu_cfg_fail(ld, PNEU_ELIMIT, NULL, "netlist", "%zu components, at most %d", n,
                         PNEU_NETLIST_MAX);
  pneu_netlist_def *d = &ld->p->netlist;
  memset(d, 0, sizeof *d);
  memset(&ld->p->sequence, 0, sizeof ld->p->sequence); /* its step program, if any, again */
  for (size_t i = 0; i < n; ++i) {
    const json_t *o = json_array_get(v, i);
    char at[48];
    snprintf(at, sizeof at, "netlist[%zu]", i);
    if (!json_is_object(o))
      return pneu_cfg_fail(ld, PNEU_ETYPE, at, at, "expected a component {\"name\": ..., "
                           "\"type\": ...}, got %s", pneu_cfg_json_kind(o));
    const char *k;
    const json_t *mv;
    json_object_foreach((json_t *)o, k, mv) {
      (void)mv;
      if (k[0] == '_' || strstr(members, k) == NULL || strchr(k, ',') || strchr(k, ' ')) {
        if (k[0] == '_') continue;
        char key[96];
        snprintf(key, sizeof key, "%s.%s", at, k);
        return pneu_cfg_fail(ld, PNEU_EKEY, key, key, "unknown member (known: %s)", members);
      }
    }
    pneu_component_def *c = &d->c[i];
    const int ii = (int)i;
    int pl = 0, pc = 0;
    pneu_status st;
    if ((st = member(ld, o, ii, "name", c->name, sizeof c->name, NULL, NULL)) ||
        (st = member(ld, o, ii, "type", c->type, sizeof c->type, NULL, NULL)) ||
        (st = member(ld, o, ii, "a", c->a, sizeof c->a, &c->port_line[0], &c->port_col[0])) ||
        (st = member(ld, o, ii, "b", c->b, sizeof c->b, &c->port_line[1], &c->port_col[1])) ||
        (st = member(ld, o, ii, "open", c->open, sizeof c->open, &c->port_line[2],
                     &c->port_col[2])) ||
        (st = params_member(ld, o, ii, &pl, &pc)) || (st = in_member(ld, o, ii)) ||
        (st = pneu_cfg_sequence_read(ld, o, ii)))
      return st;
    const pneu_comp_type *ct = pneu_comp_type_find(c->type);
    if (ct && (ct->kind == PNEU_COMP_EDGE || ct->kind == PNEU_COMP_PART ||
               ct->kind == PNEU_COMP_SIGNAL) &&
        ct->frag && !ct->first_key && !c->own && !c->params[0])
      pneu_comp_own_init(ct, ld->p, ii, NULL); /* an edge, a part or a signal source with no
                                                  group in the table: its fragment's defaults */
    const int kind = pneu_comp_kind_of(c->type);
    if ((kind == PNEU_COMP_BODY || kind == PNEU_COMP_BRAKE) && pl > 0) {
      c->port_line[2] = pl; /* a body's or brake's third place is its parameter group */
      c->port_col[2] = pc;
    }
    int vl = 0, vc = 0;
    if ((st = member(ld, o, ii, "volume", c->volume, sizeof c->volume, &vl, &vc))) return st;
    if (c->volume[0]) {
      c->port_line[2] = vl;
      c->port_col[2] = vc;
    }
    if (!c->name[0]) return pneu_cfg_fail(ld, PNEU_EPARSE, at, at, "component without a name");
    if (!c->type[0])
      return pneu_cfg_fail(ld, PNEU_EPARSE, at, at, "component \"%s\" without a type", c->name);
    if (ld->text) (void)pneu_json_locate(ld->text, ld->len, at, &c->line, &c->col);
    d->n = ii + 1;
  }
  return PNEU_OK;
}

pneu_status pneu_cfg_netlist(const pneu_loader *ld, const json_t *v) {
  const pneu_status st = pneu_cfg_netlist_read(ld, v);
  if (st != PNEU_OK) return st;
  pneu_netlist_def *d = &ld->p->netlist;
  if (pneu_netlist_compat(d) < 0) /* the article's reservoirs an older file joins (reservoir.c) */
    return pneu_cfg_fail(ld, PNEU_ELIMIT, NULL, "netlist",
                         "%d components and %d reservoirs its ports join by their old names "
                         "(the compatibility rule, docs/model.md): at most %d", d->n,
                         pneu_netlist_compat_count(d), PNEU_NETLIST_MAX);
  return PNEU_OK;
}

const char *pneu_cfg_netlist_path(const pneu_params *p, const char *key, char *buf, size_t n) {
  if (strncmp(key, "netlist.", 8) != 0) return key;
  const char *name = key + 8, *dot = strchr(name, '.');
  for (int i = 0; dot && i < p->netlist.n; ++i)
    if (strlen(p->netlist.c[i].name) == (size_t)(dot - name) &&
        strncmp(p->netlist.c[i].name, name, (size_t)(dot - name)) == 0) {
      snprintf(buf, n, "netlist[%d]%s", i, dot);
      return buf;
    }
  return key;
}

/* 1 if two netlists list the same components the same way (positions aside). */
static int same_netlist(const pneu_netlist_def *x, const pneu_netlist_def *y) {
  if (x->n != y->n) return 0;
  for (int i = 0; i < x->n; ++i) {
    const pneu_component_def *a = &x->c[i], *b = &y->c[i];
    if (strcmp(a->name, b->name) || strcmp(a->type, b->type) || strcmp(a->a, b->a) ||
        strcmp(a->b, b->b) || strcmp(a->open, b->open) || strcmp(a->volume, b->volume) ||
        strcmp(a->params, b->params) || a->own || b->own)
      return 0;
  }
  return 1;
}

pneu_status pneu_cfg_netlist_check(const pneu_loader *ld) {
  pneu_params *p = ld->p;
  if (p->netlist.n == 0) return PNEU_OK;
  /* the reference netlist of the file's level, written out (pneudrive convert), stays the
   * reference: it follows control.level like a file without the section */
  pneu_netlist_def ref, given;
  pneu_netlist_reference(p->control.level, &ref);
  given = p->netlist;
  /* the parts aside: written out or not, the article's parts are the same drive (sources.c) */
  pneu_parts_strip(&ref);
  pneu_parts_strip(&given);
  if (pneu_parts_as_implicit(p, &p->netlist) && same_netlist(&given, &ref)) {
    p->netlist.n = 0;
    return PNEU_OK;
  }
  pneu_error e;
  int bad = -1, port = -1;
  pneu_status st = pneu_netlist_check(p, &p->netlist, &e, &bad, &port);
  if (st == PNEU_OK) return PNEU_OK;
  int line = 0, col = 0;
  if (bad >= 0) {
    const pneu_component_def *c = &p->netlist.c[bad];
    line = c->line;
    col = c->col;
    if (port >= 0 && port < 3 && c->port_line[port] > 0) {
      line = c->port_line[port];
      col = c->port_col[port];
    } else if (port == 3 && c->in_line > 0) { /* its "in" (signals.h) */
      line = c->in_line;
      col = c->in_col;
    } else if (port >= PNEU_SIGNAL_PORT_AT) { /* a place of its own: a step, a transition */
      int l = 0, k = 0;
      if (pneu_signal_locate(p, bad, port, &l, &k)) {
        line = l;
        col = k;
      }
    }
  } else if (ld->text) {
    (void)pneu_json_locate(ld->text, ld->len, "netlist", &line, &col);
  }
  return pneu_cfg_emit(ld, st, line, col, NULL, e.message);
}

/* ---- writing: the section as JSON, and the conversion of an old file --------------------- */

/* Component i's own parameters (c->own, type t) as a JSON object of SI values; NULL if out of
 * memory. */
static json_t *own_json(const pneu_comp_type *t, const pneu_component_def *c) {
  json_t *own = json_object();
  for (size_t k = 0; own && k < *t->nfrag; ++k) {
    const pneu_param_info *f = &t->frag[k];
    const char *fv = (const char *)&c->own_params + f->offset;
    if (json_object_set_new(own, f->key,
                            f->kind == PNEU_PARAM_ENUM
                                ? json_string(f->enum_names[*(const int *)(const void *)fv])
                                : json_real(*(const double *)(const void *)fv)) != 0) {
      json_decref(own);
      return NULL;
    }
  }
  return own;
}

json_t *pneu_cfg_netlist_json(const pneu_netlist_def *d, const pneu_sequence_def *q) {
  json_t *arr = json_array();
  for (int i = 0; arr && i < d->n; ++i) {
    const pneu_component_def *c = &d->c[i];
    json_t *o = json_object();
    const char *keys[] = {"name", "type", "volume", "a", "b", "open", "params"};
    const char *vals[] = {c->name, c->type, c->volume, c->a, c->b, c->open, c->params};
    int ok = o != NULL;
    for (size_t k = 0; ok && k < sizeof keys / sizeof keys[0]; ++k)
      if (vals[k][0]) ok = json_object_set_new(o, keys[k], json_string(vals[k])) == 0;
    const pneu_comp_type *t = pneu_comp_type_find(c->type);
    if (ok && c->own && t && t->frag) { /* its own parameters, SI */
      json_t *own = own_json(t, c);
      ok = own && json_object_set_new(o, "params", own) == 0;
    }
    json_t *in = NULL; /* its inputs' signals (signals.h) */
    for (int k = 0; ok && t && k < PNEU_COMP_INPUTS; ++k)
      if (c->in[k][0] && t->signal && t->signal->inputs) {
        if (!in && !(in = json_object())) ok = 0;
        if (ok) ok = json_object_set_new(in, t->signal->inputs[k], json_string(c->in[k])) == 0;
      }
    if (in && ok)
      ok = json_object_set_new(o, "in", in) == 0; /* the reference taken, even on failure */
    else if (in)
      json_decref(in);
    if (ok && t && t->signal && t->signal->program && q->nsteps > 0 &&
        strcmp(q->comp, c->name) == 0) /* its step program (config_sequence.c) */
      ok = pneu_cfg_sequence_json(q, o) == 0;
    if (!ok || json_array_append_new(arr, o) != 0) {
      json_decref(arr);
      return NULL;
    }
  }
  return arr;
}

static int scalar_array(const json_t *v) {
  for (size_t i = 0; i < json_array_size(v); ++i) {
    const json_t *e = json_array_get(v, i);
    if (json_is_object(e)) return 0;
    if (json_is_array(e) && !scalar_array(e)) return 0;
  }
  return 1;
}

/* Objects one member a line; arrays of scalars (tables) on one line; arrays of objects (the
 * netlist) one object a line; numbers in their shortest exact form. */
static int put(FILE *f, const json_t *v, int indent, int inline_obj) {
  switch (json_typeof(v)) {
    case JSON_OBJECT: {
      const char *k;
      json_t *m;
      size_t i = 0, n = json_object_size(v);
      if (fputs(inline_obj ? "{" : "{\n", f) == EOF) return -1;
      json_object_foreach((json_t *)v, k, m) {
        if ((!inline_obj && fprintf(f, "%*s", indent + 2, "") < 0) ||
            pneu_json_put_string(f, k) < 0 || fputs(": ", f) == EOF ||
            put(f, m, indent + 2, inline_obj) < 0 ||
            fputs(++i < n ? (inline_obj ? ", " : ",\n") : (inline_obj ? "" : "\n"), f) == EOF)
          return -1;
      }
      return (inline_obj ? fputc('}', f) == EOF : fprintf(f, "%*s}", indent, "") < 0) ? -1 : 0;
    }
    case JSON_ARRAY: {
      const int flat = inline_obj || scalar_array(v);
      if (fputs(flat ? "[" : "[\n", f) == EOF) return -1;
      for (size_t i = 0; i < json_array_size(v); ++i) {
        if (i && fputs(flat ? ", " : ",\n", f) == EOF) return -1;
        if (!flat && fprintf(f, "%*s", indent + 2, "") < 0) return -1;
        if (put(f, json_array_get(v, i), indent + 2, 1) < 0) return -1;
      }
      return (flat ? fputc(']', f) == EOF : fprintf(f, "\n%*s]", indent, "") < 0) ? -1 : 0;
    }
    case JSON_STRING: return pneu_json_put_string(f, json_string_value(v));
    case JSON_INTEGER: return fprintf(f, "%lld", (long long)json_integer_value(v)) < 0 ? -1 : 0;
    case JSON_REAL: {
      char buf[40];
      pneu_json_fmt_num(json_real_value(v), buf, sizeof buf);
      if (!strpbrk(buf, ".eEn")) strcat(buf, ".0");
      return fputs(buf, f) == EOF ? -1 : 0;
    }
    case JSON_TRUE: return fputs("true", f) == EOF ? -1 : 0;
    case JSON_FALSE: return fputs("false", f) == EOF ? -1 : 0;
    case JSON_NULL: return fputs("null", f) == EOF ? -1 : 0;
  }
  return -1;
}

/* Remove the member at dotted path (a group "valve.muffler1") from root, and its section if
 * that is left empty. */
static void remove_group(json_t *root, const char *group) {
  char sec[64];
  const char *dot = strchr(group, '.');
  if (!dot || (size_t)(dot - group) >= sizeof sec) return;
  memcpy(sec, group, (size_t)(dot - group));
  sec[dot - group] = '\0';
  json_t *s = json_object_get(root, sec);
  if (!json_is_object(s)) return;
  (void)json_object_del(s, dot + 1);
  if (json_object_size(s) == 0) (void)json_object_del(root, sec);
}

/* The instance form of a file's netlist: each component that takes its parameters from a
 * fixed instance field of pneu_params kept for old files (pneu_param_group_compat:
 * valve.muffler1, valve.dr1, line.feed, ...) gets them inline (the values the file gave, SI),
 * and those groups leave the file. Returns the number of components rewritten, -1 if out of
 * memory. */
static int instance_form(json_t *root, pneu_params *p) {
  json_t *arr = json_object_get(root, "netlist");
  char groups[PNEU_NETLIST_MAX][64];
  int ng = 0, n = 0;
  for (int i = 0; i < p->netlist.n && i < (int)json_array_size(arr); ++i) {
    pneu_component_def *c = &p->netlist.c[i];
    const pneu_comp_type *t = pneu_comp_type_find(c->type);
    char group[64];
    size_t off;
    json_t *o = json_array_get(arr, (size_t)i);
    if (!t || !t->frag || json_is_object(json_object_get(o, "params"))) continue;
    (void)pneu_comp_group(t, c, group, sizeof group);
    if (!pneu_param_group_compat(group)) continue;
    if (!c->own) { /* a group that is still a field (line.feed ...) */
      if (!pneu_comp_group_offset(t, group, &off)) continue;
      pneu_comp_own_init(t, p, i, (const char *)p + off);
    } /* else the loader put an old group's keys on it (pneu_cfg_old_groups) */
    json_t *own = own_json(t, c);
    if (!own || json_object_set_new(o, "params", own) != 0) return -1;
    snprintf(groups[ng++], sizeof groups[0], "%s", group);
    ++n;
  }
  for (int k = 0; k < ng; ++k) remove_group(root, groups[k]);
  return n;
}

pneu_status pneu_params_convert(const char *path, FILE *out, int *converted, pneu_error *err) {
  pneu_error_clear(err);
  if (converted) *converted = 0;
  if (!path || !out) return pneu_error_set(err, PNEU_EINVAL, "convert: no file");
  pneu_params p;
  pneu_params_default(&p);
  pneu_status st = pneu_params_load_file(&p, path, err); /* located errors, validated */
  if (st != PNEU_OK) return st;
  json_error_t je;
  json_t *root = json_load_file(path, JSON_REJECT_DUPLICATES, &je);
  if (!root) return pneu_error_set(err, PNEU_EPARSE, "%s: %s", path, je.text);
  const int prop = pneu_strategy_proportional(p.control.strategy);
  json_t *given = json_object_get(root, "netlist");
  if (!given) { /* the article's netlist of its level and strategy, complete (reference.c) */
    const pneu_netlist_def *d = pneu_netlist_article(p.control.level, prop);
    if (!d) {
      json_decref(root);
      return pneu_error_set(err, PNEU_EINVAL, "convert: %s",
                            pneu_netlist_article_error(p.control.level, prop));
    }
    json_t *arr = pneu_cfg_netlist_json(d, &p.sequence);
    if (!arr || json_object_set_new(root, "netlist", arr) != 0) {
      json_decref(root);
      return pneu_error_set(err, PNEU_ENOMEM, "convert: out of memory");
    }
    if (converted) *converted = 1;
  } else {
    /* the reservoirs the compatibility rule added, declared first (reservoir.c); the parts
     * aside (below): the loaded netlist is the file's with the reservoirs before it */
    json_t *arr = given;
    pneu_netlist_def full;
    if (p.netlist.n)
      full = p.netlist;
    else /* it was the reference netlist of its level */
      pneu_netlist_reference(p.control.level, &full);
    pneu_parts_strip(&full);
    int file_parts = 0;
    for (size_t i = 0; i < json_array_size(arr); ++i) {
      const pneu_comp_type *t =
          pneu_comp_type_find(json_string_value(json_object_get(json_array_get(arr, i), "type")));
      file_parts += t && t->part;
    }
    const int added = full.n - ((int)json_array_size(arr) - file_parts);
    full.n = added > 0 ? added : 0;
    json_t *res = full.n ? pneu_cfg_netlist_json(&full, &p.sequence) : NULL;
    int ok = !full.n || res;
    for (int k = full.n - 1; ok && k >= 0; --k)
      ok = json_array_insert(arr, 0, json_array_get(res, (size_t)k)) == 0;
    json_decref(res);
    /* the parts it has implicitly, written out at its end (sources.c) */
    pneu_netlist_def d;
    memset(&d, 0, sizeof d);
    for (size_t i = 0; ok && i < json_array_size(arr) && d.n < PNEU_NETLIST_MAX; ++i, ++d.n) {
      const json_t *o = json_array_get(arr, i);
      const char *nm = json_string_value(json_object_get(o, "name"));
      const char *ty = json_string_value(json_object_get(o, "type"));
      snprintf(d.c[d.n].name, sizeof d.c[d.n].name, "%s", nm ? nm : "");
      snprintf(d.c[d.n].type, sizeof d.c[d.n].type, "%s", ty ? ty : "");
    }
    const int before = d.n;
    pneu_parts_implicit_add(p.control.level, prop, &d);
    for (int i = before; ok && i < d.n; ++i) {
      json_t *o = json_object();
      ok = o && json_object_set_new(o, "name", json_string(d.c[i].name)) == 0 &&
           json_object_set_new(o, "type", json_string(d.c[i].type)) == 0;
      if (json_array_append_new(arr, o) != 0) ok = 0;
    }
    if (!ok) {
      json_decref(root);
      return pneu_error_set(err, PNEU_ENOMEM, "convert: out of memory");
    }
    if (converted && full.n) *converted |= 2;
    if (converted && d.n > before) *converted |= 8;
    const int n = instance_form(root, &p); /* after them: the file's indices are p's */
    if (n < 0) {
      json_decref(root);
      return pneu_error_set(err, PNEU_ENOMEM, "convert: out of memory");
    }
    if (converted && n > 0) *converted |= 4;
  }
  if (put(out, root, 0, 0) < 0 || fputc('\n', out) == EOF || fflush(out) != 0 || ferror(out))
    st = pneu_error_set(err, PNEU_EIO, "convert: write error");
  json_decref(root);
  return st;
}
