/*
 * The registry of component types (types.h). A new type is one row here plus its own source
 * file, or its own file alone registering its descriptor (pneu_comp_type_register, e.g. from a
 * constructor: tests/extending/relief_like.c); nothing else names it (docs/extending.md).
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "circuit/circuit.h"
#include "circuit/frag.h"
#include "circuit/dirvalve.h"
#include "circuit/lift.h"
#include "circuit/signals.h"
#include "circuit/types.h"

/* looks: shape, style, fill, symbol, legend glyph, legend, flip */
#define NONE {"", "", "", "", "", "", 0}
static const pneu_comp_type builtin[] = {
    {"chamber", PNEU_COMP_CHAMBER, NULL, 0, NULL, NULL,
     {"box", "rounded,filled", "#e8f1fc", "", "▢", "chamber, line or channel (fixed volume)", 0},
     {"box", "filled", "#d6e6fa", "", "▭", "cylinder chamber (moving wall)", 0}, NULL, NULL, NULL, 0, NULL, NULL, NULL},
    {"restriction", PNEU_COMP_EDGE, &pneu_restriction_ops, sizeof(pneu_restriction), "valve.",
     "law", {"none", "", "", ")(", ")(", "restriction (flow law)", 0}, NONE, NULL,
     pneu_restriction_frag, &pneu_restriction_nfrag, 0, NULL, NULL, NULL},
    {"muffler", PNEU_COMP_EDGE, &pneu_restriction_ops, sizeof(pneu_restriction), "valve.", "law",
     {"box", "filled", "#f2f2f2", "≋", "≋", "muffler (silencer)", 0}, NONE, NULL,
     pneu_muffler_frag, &pneu_muffler_nfrag, 0, NULL, NULL, NULL},
    {"check_throttle", PNEU_COMP_EDGE, &pneu_check_throttle_ops, sizeof(pneu_check_throttle),
     "valve.", "throttle.law", {"none", "", "", ")(◇", ")(◇", "throttle with check valve", 0},
     NONE, NULL, pneu_check_throttle_frag, &pneu_check_throttle_nfrag, 0, NULL, NULL, NULL},
    {"relief", PNEU_COMP_EDGE, &pneu_relief_ops, 0, NULL, NULL,
     {"house", "filled", "#ffd6d6", "⇡", "⇡", "relief valve (cracking pressure)", 0}, NONE, NULL,
     pneu_relief_frag, &pneu_relief_nfrag, 0, NULL, NULL, NULL},
    {"line", PNEU_COMP_LINE, &pneu_line_face_ops, sizeof(pneu_line_params), "line.", "length",
     {"none", "", "", "═", "═", "pneumatic line (a face: the gas column between two cells)", 0},
     NONE, NULL, pneu_line_frag, &pneu_line_nfrag, 0, NULL, NULL, NULL},
    {"body", PNEU_COMP_BODY, NULL, sizeof(pneu_carriage_params), NULL, "mass",
     {"box3d", "filled", "#e4e4e4", "", "▣", "rigid body (carriage, spool)", 0}, NONE, "x",
     pneu_body_frag, &pneu_body_nfrag, 0, NULL, NULL, NULL},
    {"brake", PNEU_COMP_BRAKE, NULL, sizeof(pneu_brake_params), NULL, "type",
     {"box", "filled,diagonals", "#f4d9d9", "", "⊠", "brake", 0}, NONE, NULL,
     pneu_brake_frag, &pneu_brake_nfrag, 0, NULL, NULL, NULL},
    {"reservoir", PNEU_COMP_RESERVOIR, NULL, sizeof(pneu_reservoir), NULL, NULL,
     {"circle", "filled", "#fde9c8", "▲", "○▲", "pressure source (reservoir)", 0},
     {"triangle", "filled", "#eeeeee", "", "▽", "exhaust to atmosphere (reservoir)", 1}, NULL,
     pneu_reservoir_frag, &pneu_reservoir_nfrag, 0, pneu_reservoir_own_defaults, NULL, NULL},
    {"atmosphere", PNEU_COMP_RESERVOIR, NULL, sizeof(pneu_reservoir), NULL, NULL,
     {"triangle", "filled", "#eeeeee", "", "▽", "exhaust to atmosphere (reservoir)", 1}, NONE,
     NULL, pneu_atmosphere_frag, &pneu_atmosphere_nfrag, 1, pneu_reservoir_own_defaults, NULL, NULL},
    /* the parts that set openings (parts.h): each a netlist type, its ports in its file */
#define DIST_LOOK {"plain", "", "", "", "▯▯", "distributor (port map)", 0}
    {"sensor_valve", PNEU_COMP_PART, NULL, 0, NULL, NULL, DIST_LOOK, NONE, "ports", NULL,
     NULL, 0, NULL, &pneu_sensor_distributor_part, NULL},
    {"main_valve", PNEU_COMP_PART, NULL, 0, NULL, NULL, DIST_LOOK, NONE, "ports", NULL,
     NULL, 0, NULL, &pneu_main_distributor_part, NULL},
    {"brake_valve", PNEU_COMP_PART, NULL, 0, NULL, NULL, DIST_LOOK, NONE, "ports", NULL,
     NULL, 0, NULL, &pneu_brake_distributor_part, NULL},
    {"prop_valve", PNEU_COMP_PART, NULL, 0, NULL, NULL, DIST_LOOK, NONE, "ports",
     NULL, NULL, 0, NULL, &pneu_proportional_distributor_part, NULL},
#undef DIST_LOOK
    /* the directional valves (dirvalve.c): their ports are their flow paths */
#define DV_(nm, part_, frag_, nfrag_, sym)                                                    \
  {.name = nm, .kind = PNEU_COMP_PART, .params_size = sizeof(pneu_dirvalve_params),             \
   .look = {"box", "filled", "#eef3ff", sym, sym, "directional valve (flow paths)", 0},         \
   .alt = NONE, .out_port = "ports", .frag = frag_, .nfrag = nfrag_, .part = part_}
    DV_("valve_2_2", &pneu_valve22_part, pneu_dirvalve_frag, &pneu_dirvalve_nfrag, "2/2"),
    DV_("valve_3_2", &pneu_valve32_part, pneu_dirvalve_frag, &pneu_dirvalve_nfrag, "3/2"),
    DV_("valve_5_2", &pneu_valve52_part, pneu_dirvalve_frag, &pneu_dirvalve_nfrag, "5/2"),
    DV_("valve_5_3", &pneu_valve53_part, pneu_dirvalve53_frag, &pneu_dirvalve53_nfrag, "5/3"),
#undef DV_
    /* the pressure-switched parts (lift.h): their ports are their paths */
#define LP_(nm, part_, frag_, nfrag_, sym, legend)                                            \
  {.name = nm, .kind = PNEU_COMP_PART, .params_size = 0,                                        \
   .look = {"box", "filled", "#f3eeff", sym, sym, legend, 0}, .alt = NONE, .out_port = "ports", \
   .frag = frag_, .nfrag = nfrag_, .part = part_}
    LP_("regulator", &pneu_regulator_part, pneu_regulator_frag, &pneu_regulator_nfrag, "⊜",
        "pressure regulator (reducing, relieving)"),
    LP_("quick_exhaust", &pneu_quick_exhaust_part, pneu_quick_exhaust_frag,
        &pneu_quick_exhaust_nfrag, "⊳", "quick-exhaust valve"),
    LP_("pilot_check", &pneu_pilot_check_part, pneu_pilot_check_frag, &pneu_pilot_check_nfrag,
        "◇", "pilot-operated check valve"),
#undef LP_
    {"jet_sensor", PNEU_COMP_PART, NULL, 0, NULL, NULL,
     {"diamond", "filled", "#e2f4e2", "", "◇", "sensor", 0}, NONE, "nozzles", NULL, NULL, 0, NULL,
     &pneu_jet_sensor_part, NULL},
    {"plc", PNEU_COMP_PART, NULL, 0, NULL, NULL,
     {"component", "filled", "#fff6bf", "", "▤", "logic controller (PLC)", 0}, NONE, "out", NULL,
     NULL, 0, NULL, &pneu_controller_part, &pneu_controller_signal_ops},
    {"pressure_sensor", PNEU_COMP_PART, NULL, 0, NULL, NULL,
     {"diamond", "filled", "#e2f4e2", "", "◇", "sensor", 0}, NONE, "out", NULL, NULL, 0, NULL,
     &pneu_pressure_sensor_part, NULL},
    /* the sources of named signals (signals.h), each in its own file */
    {"signal_step", PNEU_COMP_SIGNAL, NULL, 0, NULL, NULL,
     {"cds", "filled", "#fff6bf", "", "⎍", "signal stepped at a time (push button)", 0}, NONE,
     "out", pneu_sigstep_frag, &pneu_sigstep_nfrag, 0, NULL, NULL, &pneu_sigstep_ops},
    {"sequence", PNEU_COMP_SIGNAL, NULL, 0, NULL, NULL,
     {"component", "filled", "#fff6bf", "", "☰", "step controller (GRAFCET-like program)", 0},
     NONE, "out", NULL, NULL, 0, NULL, NULL, &pneu_sequence_ops},
    {"pressure_switch", PNEU_COMP_SIGNAL, NULL, 0, NULL, NULL,
     {"diamond", "filled", "#e2f4e2", "", "◇p", "pressure switch (threshold, hysteresis)", 0},
     NONE, "out", pneu_pressure_switch_frag, &pneu_pressure_switch_nfrag, 0, NULL, NULL,
     &pneu_pressure_switch_ops},
    {"limit_switch", PNEU_COMP_SIGNAL, NULL, 0, NULL, NULL,
     {"diamond", "filled", "#e2f4e2", "", "◇x", "limit switch / proximity sensor", 0}, NONE,
     "out", pneu_limit_switch_frag, &pneu_limit_switch_nfrag, 0, NULL, NULL,
     &pneu_limit_switch_ops},
};
#undef NONE
enum { NBUILTIN = (int)(sizeof builtin / sizeof builtin[0]), MAX_REGISTERED = 16 };

/* The types registered at run time (pneu_comp_type_register), after the built-in ones. */
static const pneu_comp_type *registered[MAX_REGISTERED];
static int nregistered;

pneu_status pneu_comp_type_register(const pneu_comp_type *t) {
  if (!t || !t->name || !*t->name || strlen(t->name) >= sizeof ((pneu_component_def *)0)->type)
    return PNEU_EINVAL;
  if (pneu_comp_type_describe(t->name)) return PNEU_EKEY; /* a name of its own */
  if (nregistered >= MAX_REGISTERED) return PNEU_ELIMIT;
  if (t->params_size > sizeof(pneu_own_params) || (t->frag && !t->nfrag)) return PNEU_EINVAL;
  if ((t->kind == PNEU_COMP_EDGE || t->kind == PNEU_COMP_LINE) && (!t->ops || !t->ops->flow))
    return PNEU_EINVAL;
  if (t->part) { /* a port that follows a spool names one the part declares (parts.h) */
    int nspools = 0;
    while (t->part->spools && t->part->spools[nspools].name) ++nspools;
    for (size_t k = 0; k < *t->part->nports; ++k)
      for (int f = 0; f < 4; ++f) {
        const pneu_port_factor *pf = f < 2 ? &t->part->ports[k].program[f]
                                           : &t->part->ports[k].circuit[f - 2];
        if (pf->kind == PNEU_PF_SPOOL && (pf->arg < 0 || pf->arg >= nspools)) return PNEU_EINVAL;
      }
  }
  registered[nregistered++] = t;
  return PNEU_OK;
}
_Static_assert(sizeof(pneu_check_throttle) <= sizeof(pneu_own_params) &&
                   sizeof(pneu_brake_params) <= sizeof(pneu_own_params) &&
                   sizeof(pneu_carriage_params) <= sizeof(pneu_own_params),
               "a type's parameters fit a component's own (pneu_own_params.raw)");

/* A netlist's types (the engine's parts are not written in one). */
const pneu_comp_type *pneu_comp_type_find(const char *name) {
  const pneu_comp_type *t = pneu_comp_type_describe(name);
  return t && (t->kind != PNEU_COMP_PART || t->part) ? t : NULL;
}

const pneu_comp_type *pneu_comp_type_describe(const char *name) {
  for (int i = 0; name && i < pneu_comp_type_count(); ++i)
    if (strcmp(pneu_comp_type_at(i)->name, name) == 0) return pneu_comp_type_at(i);
  return NULL;
}

int pneu_comp_kind_of(const char *name) {
  const pneu_comp_type *t = pneu_comp_type_find(name);
  return t ? (int)t->kind : -1;
}

int pneu_comp_type_count(void) { return NBUILTIN + nregistered; }

const pneu_comp_type *pneu_comp_type_at(int i) {
  if (i >= 0 && i < NBUILTIN) return &builtin[i];
  return i >= NBUILTIN && i < NBUILTIN + nregistered ? registered[i - NBUILTIN] : NULL;
}

const char *pneu_comp_type_names(char *buf, size_t n) {
  size_t len = 0;
  if (n) buf[0] = '\0';
  for (int i = 0; i < pneu_comp_type_count() && len < n; ++i) {
    const pneu_comp_type *t = pneu_comp_type_at(i);
    if (t->kind == PNEU_COMP_PART && !t->part) continue;
    const int w = snprintf(buf + len, n - len, "%s%s", len ? ", " : "", t->name);
    if (w < 0) break;
    len += (size_t)w;
  }
  return buf;
}

const char *pneu_comp_own_types(char *buf, size_t n) {
  size_t len = 0;
  if (n) buf[0] = '\0';
  for (int i = 0; i < pneu_comp_type_count() && len < n; ++i) {
    const pneu_comp_type *t = pneu_comp_type_at(i);
    if (!t->frag) continue;
    const int w = snprintf(buf + len, n - len, "%s%s", len ? ", " : "", t->name);
    if (w < 0) break;
    len += (size_t)w;
  }
  return buf;
}

const char *pneu_comp_group(const pneu_comp_type *t, const pneu_component_def *c, char *buf,
                            size_t n) {
  if (c->params[0])
    snprintf(buf, n, "%s", c->params);
  else
    snprintf(buf, n, "%s%s", t->group_prefix ? t->group_prefix : "", c->name);
  return buf;
}

int pneu_comp_group_offset(const pneu_comp_type *t, const char *group, size_t *off) {
  if (!t->first_key) return 0;
  char key[128];
  snprintf(key, sizeof key, "%s.%s", group, t->first_key);
  const pneu_param_info *in = pneu_param_find(key);
  if (!in) return 0;
  *off = in->offset;
  return 1;
}

const pneu_param_info *pneu_comp_frag_find(const pneu_comp_type *t, const char *key) {
  for (size_t i = 0; t && t->frag && key && i < *t->nfrag; ++i)
    if (strcmp(t->frag[i].key, key) == 0) return &t->frag[i];
  return NULL;
}

const char *pneu_comp_frag_keys(const pneu_comp_type *t, char *buf, size_t n) {
  size_t len = 0;
  if (n) buf[0] = '\0';
  for (size_t i = 0; t->frag && i < *t->nfrag && len < n; ++i) {
    const int w = snprintf(buf + len, n - len, "%s%s", len ? ", " : "", t->frag[i].key);
    if (w < 0) break;
    len += (size_t)w;
  }
  return buf;
}

static size_t own_offset(int i) {
  return offsetof(pneu_params, netlist.c) + (size_t)i * sizeof(pneu_component_def) +
         offsetof(pneu_component_def, own_params);
}

void pneu_comp_own_init(const pneu_comp_type *t, pneu_params *p, int i, const void *src) {
  pneu_component_def *c = &p->netlist.c[i];
  memset(&c->own_params, 0, sizeof c->own_params);
  c->own = 1;
  if (src) {
    memcpy(&c->own_params, src, t->params_size);
    return;
  }
  for (size_t k = 0; t->frag && k < *t->nfrag; ++k) {
    const pneu_param_info *f = &t->frag[k];
    void *v = (char *)&c->own_params + f->offset;
    if (f->kind == PNEU_PARAM_ENUM)
      *(int *)v = (int)f->def;
    else if (f->kind == PNEU_PARAM_REAL)
      *(double *)v = f->def;
  }
  if (t->own_defaults) t->own_defaults(t, p, &c->own_params);
}

void pneu_comp_own_info(const pneu_params *p, int i, const pneu_param_info *f, const char *via,
                        char *buf, size_t n, pneu_param_info *out) {
  snprintf(buf, n, "netlist.%s.%s%s", p->netlist.c[i].name, via, f->key);
  *out = *f;
  out->key = buf;
  out->offset = own_offset(i) + f->offset;
}

pneu_status pneu_comp_own_check(const pneu_comp_type *t, const pneu_component_def *c,
                                pneu_error *err) {
  for (size_t k = 0; c->own && t->frag && k < *t->nfrag; ++k) {
    const pneu_param_info *f = &t->frag[k];
    const char *v = (const char *)&c->own_params + f->offset;
    char range[160];
    pneu_param_range_text(f, range, sizeof range);
    if (f->kind == PNEU_PARAM_REAL) {
      const double x = *(const double *)(const void *)v;
      if (!pneu_param_in_range(f, x))
        return pneu_error_set(err, PNEU_ECONSIST, "netlist.%s.params.%s: %g is out of range %s",
                              c->name, f->key, x, range);
      if ((f->flags & PNEU_PARAM_WHOLE) && x != floor(x))
        return pneu_error_set(err, PNEU_ECONSIST, "netlist.%s.params.%s: %g is not a whole "
                              "number", c->name, f->key, x);
    }
    if (f->kind == PNEU_PARAM_ENUM) {
      int count = 0;
      while (f->enum_names[count]) ++count;
      const int e = *(const int *)(const void *)v;
      if (e < 0 || e >= count)
        return pneu_error_set(err, PNEU_ECONSIST, "netlist.%s.params.%s: %d is not one of %s",
                              c->name, f->key, e, range);
    }
  }
  return PNEU_OK;
}

int pneu_comp_params_offset(const pneu_comp_type *t, const pneu_netlist_def *d, int i,
                            size_t *off) {
  if (d->c[i].own && t->frag) {
    *off = own_offset(i);
    return 1;
  }
  char group[64];
  return pneu_comp_group_offset(t, pneu_comp_group(t, &d->c[i], group, sizeof group), off);
}

int pneu_comp_instance_of(const pneu_netlist_def *d, const char *key, const char **rest) {
  if (!key || strncmp(key, "netlist.", 8) != 0) return -1;
  const char *name = key + 8, *dot = strchr(name, '.');
  for (int j = 0; dot && j < d->n; ++j)
    if (strlen(d->c[j].name) == (size_t)(dot - name) &&
        strncmp(d->c[j].name, name, (size_t)(dot - name)) == 0) {
      const char *k = dot + 1;
      if (strncmp(k, "params.", 7) == 0) k += 7;
      if (rest) *rest = k;
      return j;
    }
  return -1;
}

int pneu_param_find_prefix(const char *prefix) {
  size_t count, n = strlen(prefix);
  const pneu_param_info *tab = pneu_param_table(&count);
  for (size_t i = 0; i < count; ++i)
    if (strncmp(tab[i].key, prefix, n) == 0 && tab[i].key[n] == '.') return 1;
  return 0;
}

/* PREFIX.NAME.KEY (valve.supply.d), the table's group of the article's component NAME of a type
 * with a group prefix (restriction, muffler: valve.; line: line.), when no component reads the
 * group and component NAME carries its own parameters: 1, *inst NAME's index and *rest KEY (the
 * key stands for that instance's); else -1 (the table's field is the one). */
static int group_alias(const pneu_params *p, const char *key, int *inst, const char **rest) {
  int readers = 0, owner = -1;
  const char *k = NULL;
  for (int ti = 0; ti < pneu_comp_type_count(); ++ti) {
    const pneu_comp_type *t = pneu_comp_type_at(ti);
    const size_t n = t->group_prefix ? strlen(t->group_prefix) : 0;
    if (!n || !t->frag || strncmp(key, t->group_prefix, n) != 0) continue;
    for (const char *d = strchr(key + n, '.'); d; d = strchr(d + 1, '.')) {
      char group[64];
      size_t off;
      if ((size_t)(d - key) >= sizeof group) break;
      snprintf(group, sizeof group, "%.*s", (int)(d - key), key);
      if (!pneu_comp_frag_find(t, d + 1) || !pneu_comp_group_offset(t, group, &off)) continue;
      for (int j = 0; j < p->netlist.n; ++j) {
        const pneu_component_def *c = &p->netlist.c[j];
        char g[64];
        if (pneu_comp_type_find(c->type) != t) continue;
        if (!c->own && strcmp(pneu_comp_group(t, c, g, sizeof g), group) == 0) ++readers;
        if (c->own && strcmp(c->name, group + n) == 0) owner = j, k = d + 1;
      }
    }
  }
  if (readers || owner < 0) return -1;
  if (inst) *inst = owner;
  if (rest) *rest = k;
  return 1;
}

int pneu_param_alias(const pneu_params *p, const char *key, int *inst, const char **rest) {
  const char *dot = key ? strchr(key, '.') : NULL;
  char group[64];
  if (!p || p->netlist.n == 0 || !dot || (size_t)(dot - key) >= sizeof group) return -1;
  snprintf(group, sizeof group, "%.*s", (int)(dot - key), key);
  for (int k = 0; k < pneu_comp_type_count(); ++k) {
    const pneu_comp_type *t = pneu_comp_type_at(k);
    size_t off;
    if ((t->kind != PNEU_COMP_BODY && t->kind != PNEU_COMP_BRAKE) || !t->frag ||
        !pneu_comp_frag_find(t, dot + 1) || !pneu_comp_group_offset(t, group, &off))
      continue;
    int readers = 0, owners = 0;
    for (int j = 0; j < p->netlist.n; ++j) {
      const pneu_component_def *c = &p->netlist.c[j];
      char g[64];
      if (pneu_comp_type_find(c->type) != t) continue;
      if (!c->own && strcmp(pneu_comp_group(t, c, g, sizeof g), group) == 0) ++readers;
      if (c->own && owners++ == 0 && inst) *inst = j;
    }
    if (readers || owners == 0) return -1;
    if (rest) *rest = dot + 1;
    return owners;
  }
  return group_alias(p, key, inst, rest);
}

int pneu_param_lookup(const pneu_params *p, const char *key, pneu_param_info *out) {
  const pneu_param_info *in = pneu_param_find(key);
  const char *k;
  int i = -1;
  const int alias = in ? pneu_param_alias(p, key, &i, &k) : -1;
  if (alias > 1) return 0; /* carriage.KEY with several bodies of their own: none is the one */
  if (in && alias < 0) {
    if (out) *out = *in;
    return 1;
  }
  if (i < 0) i = p ? pneu_comp_instance_of(&p->netlist, key, &k) : -1;
  for (const char *d = strchr(key, '.'); p && i < 0 && d; d = strchr(d + 1, '.')) {
    /* an old group's key (valve.muffler1.d: no field any more) is its first user's */
    char group[64];
    if ((size_t)(d - key) >= sizeof group) break;
    snprintf(group, sizeof group, "%.*s", (int)(d - key), key);
    if (!pneu_param_group_compat(group) || pneu_param_find_prefix(group)) continue;
    for (int j = 0; j < p->netlist.n && i < 0; ++j) {
      const pneu_comp_type *t = pneu_comp_type_find(p->netlist.c[j].type);
      char g[64];
      if (t && t->frag && strcmp(pneu_comp_group(t, &p->netlist.c[j], g, sizeof g), group) == 0)
        i = j, k = d + 1;
    }
  }
  if (i < 0) return 0;
  const pneu_comp_type *t = pneu_comp_type_find(p->netlist.c[i].type);
  const pneu_param_info *f = pneu_comp_frag_find(t, k);
  size_t off;
  if (!f || !pneu_comp_params_offset(t, &p->netlist, i, &off)) return 0;
  if (out) {
    *out = *f;
    out->key = key;
    out->offset = off + f->offset;
  }
  return 1;
}

const pneu_param_info *pneu_param_fragment(int i, const char **type, size_t *count) {
  for (int k = 0; k < pneu_comp_type_count(); ++k)
    if (pneu_comp_type_at(k)->frag && i-- == 0) {
      const pneu_comp_type *t = pneu_comp_type_at(k);
      if (type) *type = t->name;
      if (count) *count = *t->nfrag;
      return t->frag;
    }
  if (count) *count = 0;
  return NULL;
}
