/*
 * Opening sources: a restriction's "open" is "open", "shut" or "PART.PORT", the port PORT of
 * the netlist's part PART. The part is a component of a type with a part descriptor (parts.h:
 * the distributors, the proportional Р2, the jet sensor, the PLC, each in its own file); its
 * type says how the port's opening is computed at the level of the file. Nothing here knows a
 * part by name: the article's parts (the parts of its netlist of the level and strategy, data:
 * pneu_netlist_article) are added implicitly to a netlist that declares no part of their type,
 * under the name the article's netlist gives them (the one compatibility rule,
 * docs/extending.md). The "known: ..." list of a bad source is made from the parts of the
 * netlist and their types' ports.
 */
#include <stddef.h>
#include <stdio.h>
#include <string.h>

#include "circuit/circuit.h"
#include "circuit/dirvalve.h"
#include "circuit/lift.h"
#include "circuit/parts.h"
#include "circuit/signals.h"
#include "circuit/sources.h"
#include "circuit/types.h"
#include "pneudrive/netlist.h"

const pneu_part_port *pneu_part_find_port(const pneu_part_desc *d, const char *name) {
  for (size_t i = 0; d && name && i < *d->nports; ++i)
    if (strcmp(d->ports[i].name, name) == 0) return &d->ports[i];
  return NULL;
}

/* 1 if a part of descriptor pd exists at p's level and strategy. */
static int fits(const pneu_part_desc *pd, int level, int proportional) {
  const int lv = level == PNEU_LEVEL_CIRCUIT ? PNEU_PART_CIRCUIT : PNEU_PART_PROGRAM;
  if (!(pd->levels & lv)) return 0;
  return pd->proportional == 0 || (pd->proportional > 0) == (proportional != 0);
}

/* The article's part of type t at a level and strategy: the component of that type in the
 * article's netlist (data, pneu_netlist_article); NULL if it has none, or if the part does not
 * fit the level and strategy. */
static const pneu_component_def *article_part(const pneu_comp_type *t, int level, int prop) {
  if (!t->part || !fits(t->part, level, prop)) return NULL;
  const pneu_netlist_def *a = pneu_netlist_article(level, prop);
  for (int i = 0; a && i < a->n; ++i)
    if (strcmp(a->c[i].type, t->name) == 0) return &a->c[i];
  return NULL;
}

/* The implicit part of type t in d (the article's): NULL if the article has none at the level
 * and strategy, or if d has a component of its name or of that type. */
static const pneu_component_def *implicit(const pneu_comp_type *t, const pneu_netlist_def *d,
                                          int level, int prop) {
  const pneu_component_def *a = article_part(t, level, prop);
  for (int i = 0; a && i < d->n; ++i)
    if (strcmp(d->c[i].name, a->name) == 0 || pneu_comp_type_find(d->c[i].type) == t) return NULL;
  return a;
}

int pneu_parts_list(const pneu_params *p, const pneu_netlist_def *d, pneu_part_ref *out,
                    int max) {
  int n = 0;
  for (int i = 0; i < d->n && n < max; ++i) {
    const pneu_comp_type *t = pneu_comp_type_find(d->c[i].type);
    if (t && t->part) out[n++] = (pneu_part_ref){d->c[i].name, t, i};
  }
  const int prop = pneu_strategy_proportional(p->control.strategy);
  for (int k = 0; k < pneu_comp_type_count() && n < max; ++k) {
    const pneu_comp_type *t = pneu_comp_type_at(k);
    const pneu_component_def *a = implicit(t, d, p->control.level, prop);
    if (a) out[n++] = (pneu_part_ref){a->name, t, -1};
  }
  return n;
}

void pneu_parts_implicit_add(int level, int proportional, pneu_netlist_def *d) {
  for (int k = 0; k < pneu_comp_type_count(); ++k) {
    const pneu_comp_type *t = pneu_comp_type_at(k);
    const pneu_component_def *a = d->n < PNEU_NETLIST_MAX ? implicit(t, d, level, proportional)
                                                          : NULL;
    if (a) d->c[d->n++] = *a; /* as the article's netlist declares it */
  }
}

void pneu_parts_strip(pneu_netlist_def *d) {
  int n = 0;
  for (int i = 0; i < d->n; ++i) {
    const pneu_comp_type *t = pneu_comp_type_find(d->c[i].type);
    if (!(t && t->part)) {
      if (n != i) d->c[n] = d->c[i];
      ++n;
    }
  }
  d->n = n;
}

int pneu_parts_as_implicit(const pneu_params *p, const pneu_netlist_def *d) {
  const int prop = pneu_strategy_proportional(p->control.strategy);
  for (int i = 0; i < d->n; ++i) {
    const pneu_comp_type *t = pneu_comp_type_find(d->c[i].type);
    const pneu_component_def *a = t && t->part ? article_part(t, p->control.level, prop) : NULL;
    if (t && t->part &&
        !(a && strcmp(d->c[i].name, a->name) == 0 && strcmp(d->c[i].a, a->a) == 0 &&
          strcmp(d->c[i].b, a->b) == 0)) /* as the article's netlist declares it, ports too */
      return 0;
  }
  return 1;
}

/* "open, shut, PART.PORT, ..." of parts (with_any: the two that belong to no part) into buf
 * (size n). */
static void known(const pneu_part_ref *parts, int nparts, int with_any, char *buf, size_t n) {
  int len = snprintf(buf, n, "%s", with_any ? "open, shut" : "");
  for (int i = 0; i < nparts; ++i)
    for (size_t k = 0; k < *parts[i].type->part->nports && len >= 0 && (size_t)len < n; ++k)
      len += snprintf(buf + len, n - (size_t)len, "%s%s.%s", len ? ", " : "", parts[i].name,
                      parts[i].type->part->ports[k].name);
}

/* The circuit's spool of part `part` declared arg-th by its type (spools.c), -1 if none (the
 * program level, or no spools given: the check). */
static int spool_of(const pneu_spools *sp, const pneu_part_ref *part, int arg) {
  const pneu_part_spool *decl = part->type->part->spools;
  for (int i = 0; sp && decl && i < sp->n; ++i)
    if (sp->def[i].decl == &decl[arg] && strcmp(sp->def[i].part, part->name) == 0) return i;
  return -1;
}

/* The signal part's input k is bound to (its component's "in"), -1 if none (an implicit part
 * binds none; the check requires every input bound). */
static int input_signal(const pneu_params *p, const pneu_netlist_def *d, const pneu_part_ref *part,
                        int k) {
  if (part->index < 0 || k < 0 || k >= PNEU_COMP_INPUTS) return -1;
  pneu_signals s;
  (void)pneu_signals_collect(p, d, &s);
  return pneu_signal_find(&s, d->c[part->index].in[k]);
}

static pneu_factor factor(const pneu_params *p, const pneu_layout *L, const pneu_spools *sp,
                          const pneu_netlist_def *d, const pneu_part_ref *part,
                          const pneu_port_factor *f, const pneu_restriction *r, int flip) {
  const int inv = f->invert ^ flip;
  switch (f->kind) {
    case PNEU_PF_SIGNAL: {
      const int s = input_signal(p, d, part, f->arg);
      if (s >= 0) return pneu_factor_signal(s, inv);
      return (pneu_factor){.kind = PNEU_SIG_ONE, .invert = 1, .ix = -1}; /* unbound: shut */
    }
    case PNEU_PF_PLC: return pneu_factor_plc((pneu_plc_output)f->arg, inv);
    case PNEU_PF_SPOOL: { /* the part's own spool arg */
      const pneu_part_spool *decl = part->type->part->spools;
      const int i = spool_of(sp, part, f->arg);
      const size_t off = decl[f->arg].params_off;
      const pneu_spool_params *s = (const pneu_spool_params *)(const void *)((const char *)p + off);
      return pneu_factor_spool(i >= 0 ? L->xs[i] : -1, s->stroke, inv);
    }
    case PNEU_PF_TABLE:
      return pneu_factor_table(f->arg == 1 ? offsetof(pneu_params, valve.nozzle1_area)
                                           : offsetof(pneu_params, valve.nozzle2_area),
                               L->bx[pneu_part_body(d, part->index)], /* its body's x */
                               pneu_area_of_diameter(r->d));
    case PNEU_PF_PROP: return pneu_factor_prop(L->u, f->invert, p->control.prop.deadband);
    case PNEU_PF_VALVE: return pneu_dirvalve_factor(d, part->index, f->arg, inv);
    case PNEU_PF_LIFT: return pneu_lift_factor(part->index, f->arg);
    case PNEU_PF_ONE:
    case PNEU_PF_NONE:
    default: return (pneu_factor){.kind = PNEU_SIG_ONE, .ix = -1};
  }
}

/* Who sets factor f of part `self`: its name, the controller's or the spool's. */
static const char *via_of(const pneu_port_factor *f, const pneu_part_ref *self,
                          const pneu_part_ref *parts, int nparts, const pneu_spools *sp) {
  if (f->via == PNEU_VIA_SPOOL) {
    const int i = spool_of(sp, self, f->arg);
    return i >= 0 ? sp->def[i].who : NULL;
  }
  if (f->via == PNEU_VIA_PLC)
    for (int i = 0; i < nparts; ++i)
      if (parts[i].type->part->role == PNEU_PART_CONTROLLER) return parts[i].name;
  return self->name;
}

#define MAX_PARTS PNEU_NETLIST_MAX

int pneu_open_source(const pneu_params *p, const pneu_layout *L, const pneu_spools *sp,
                     const pneu_netlist_def *d, const char *name, size_t r_off,
                     pneu_opening_src *o, const char *via[2], char *why, size_t nwhy) {
  via[0] = via[1] = NULL;
  if (!*name || strcmp(name, "open") == 0) {
    *o = pneu_open1((pneu_factor){.kind = PNEU_SIG_ONE, .ix = -1});
    return 1;
  }
  if (strcmp(name, "shut") == 0) {
    *o = pneu_open_shut();
    return 1;
  }
  pneu_part_ref parts[MAX_PARTS];
  const int nparts = pneu_parts_list(p, d, parts, MAX_PARTS);
  const char *dot = strrchr(name, '.');
  const size_t len = dot ? (size_t)(dot - name) : 0;
  const pneu_part_ref *part = NULL;
  for (int i = 0; dot && i < nparts && !part; ++i)
    if (strlen(parts[i].name) == len && strncmp(parts[i].name, name, len) == 0) part = &parts[i];
  char list[768];
  if (!part) {
    pneu_signals sigs; /* a named signal: the opening follows it (signals.h) */
    (void)pneu_signals_collect(p, d, &sigs);
    const int s = pneu_signal_find(&sigs, name);
    if (s >= 0) {
      *o = pneu_open1(pneu_factor_signal(s, 0));
      via[0] = d->c[sigs.src[sigs.source[s]].comp].name; /* its source */
      return 1;
    }
    known(parts, nparts, 1, list, sizeof list);
    if (sigs.n > 0) {
      const size_t len0 = strlen(list);
      char names[512];
      snprintf(list + len0, sizeof list - len0, "; signals: %s",
               pneu_signal_names(&sigs, names, sizeof names));
    }
    for (int i = 0; dot && i < d->n; ++i)
      if (strlen(d->c[i].name) == len && strncmp(d->c[i].name, name, len) == 0) {
        snprintf(why, nwhy, "\"%s\": %s is a %s, which %s (known: %s)", name,
                 d->c[i].name, d->c[i].type,
                 pneu_comp_kind_of(d->c[i].type) == PNEU_COMP_SIGNAL ? "has no such signal"
                                                                     : "sets no opening",
                 list);
        return 0;
      }
    snprintf(why, nwhy, "no opening source \"%s\" (known: %s)", name, list);
    return 0;
  }
  const pneu_part_desc *pd = part->type->part;
  const pneu_part_port *port = pneu_part_find_port(pd, dot + 1);
  if (!port) {
    for (int k = 0; k < pneu_comp_type_count(); ++k) { /* a port of a part of another strategy */
      const pneu_comp_type *t = pneu_comp_type_at(k);
      if (t->part && t != part->type && t->part->needs && t->part->needs[0] &&
          pneu_part_find_port(t->part, dot + 1)) {
        snprintf(why, nwhy, "\"%s\" is a port of the %s, which %s", name, t->part->what,
                 t->part->needs);
        return 0;
      }
    }
    known(part, 1, 0, list, sizeof list);
    snprintf(why, nwhy, "no port \"%s\" of %s, a %s (known: %s)", dot + 1, part->name,
             part->type->name, list);
    return 0;
  }
  const int circuit = p->control.level == PNEU_LEVEL_CIRCUIT;
  const int flip = port->brake_flips && pneu_engine_brake(p)->type == PNEU_BRAKE_SPRING;
  const pneu_restriction *r = (const pneu_restriction *)(const void *)((const char *)p + r_off);
  const pneu_port_factor *f = circuit ? port->circuit : port->program;
  if (f[0].kind == PNEU_PF_NONE) {
    *o = pneu_open_shut();
    return 1;
  }
  via[0] = via_of(&f[0], part, parts, nparts, sp);
  if (f[1].kind == PNEU_PF_NONE) {
    *o = pneu_open1(factor(p, L, sp, d, part, &f[0], r, flip));
    return 1;
  }
  const char *v1 = via_of(&f[1], part, parts, nparts, sp);
  via[1] = v1 != via[0] ? v1 : NULL;
  *o = pneu_open2(factor(p, L, sp, d, part, &f[0], r, flip),
                  factor(p, L, sp, d, part, &f[1], r, flip));
  return 1;
}

int pneu_part_check(const pneu_params *p, const pneu_netlist_def *d, int i, char *why, size_t n,
                    int *port) {
  const pneu_component_def *c = &d->c[i];
  const pneu_comp_type *t = pneu_comp_type_find(c->type);
  const pneu_part_desc *pd = t->part;
  const char *given[] = {c->a, c->b, c->open, c->volume, c->params};
  const char *member[] = {"a", "b", "open", "volume", "params"};
  const int circuit = p->control.level == PNEU_LEVEL_CIRCUIT;
  const int valve = pneu_dirvalve_positions(pd) > 0, lift = pneu_lift_kind_of(pd) != NULL;
  const int own_check = valve || lift; /* a valve binds its actuators, a lift part its nodes */
  if (valve && !pneu_dirvalve_check(p, d, i, why, n, port)) return 0;
  if (lift && !pneu_lift_check(p, d, i, why, n, port)) return 0;
  for (int k = 0; k < 5 && own_check; ++k) given[k] = ""; /* its own rules took them */
  for (int k = 0; k < 2 && circuit; ++k) { /* a spool's face: a port the type's spools declare */
    const pneu_part_spool *face = NULL;
    for (const pneu_part_spool *s = pd->spools; s && s->name && !face; ++s)
      if (s->drive == PNEU_SPOOL_PRESSURE && (s->face_port[0] == k || s->face_port[1] == k))
        face = s;
    if (!given[k][0] || !face) continue;
    const int j = pneu_net_def_find(d, given[k]);
    const int kind = j >= 0 ? pneu_comp_kind_of(d->c[j].type) : -1;
    *port = k;
    if (kind != PNEU_COMP_CHAMBER && kind != PNEU_COMP_RESERVOIR) {
      snprintf(why, n, "netlist.%s.%s: joined to \"%s\", %s: port %s is face %c of its %s "
               "(circuit level) and takes a chamber or a reservoir", c->name, member[k],
               given[k], j >= 0 ? "which is no chamber" : "which is not a component",
               member[k], face->face_port[0] == k ? '+' : '-', face->name);
      return 0;
    }
    given[k] = ""; /* accepted */
  }
  const int reads_body = pd->role == PNEU_PART_CONTROLLER || pd->role == PNEU_PART_JET_SENSOR;
  if (reads_body && given[0][0]) { /* port a: the body whose x (and v) it reads */
    *port = 0;
    if (pneu_body_index(d, given[0]) < 0) {
      const int j = pneu_net_def_find(d, given[0]);
      snprintf(why, n, "netlist.%s.a: joined to \"%s\", %s: port a of a %s names the body whose "
               "position it reads (a component of type body)", c->name, given[0],
               j >= 0 ? "which is no body" : "which is not a component", c->type);
      return 0;
    }
    given[0] = ""; /* accepted */
  }
  for (int k = 0; k < 2 && pd->role == PNEU_PART_PRESSURE_SENSOR; ++k) { /* the chambers it reads */
    if (!given[k][0]) continue;
    const int j = pneu_net_def_find(d, given[k]);
    *port = k;
    if (pneu_comp_kind_of(j >= 0 ? d->c[j].type : NULL) != PNEU_COMP_CHAMBER) {
      snprintf(why, n, "netlist.%s.%s: joined to \"%s\", %s: a %s reads the pressure of the "
               "chamber its port %s names (in%c)", c->name, member[k], given[k],
               j >= 0 ? "which is no chamber" : "which is not a component", c->type, member[k],
               k ? '-' : '+');
      return 0;
    }
    if (k == 1 && strcmp(c->a, c->b) == 0) {
      snprintf(why, n, "netlist.%s: both ports on \"%s\" (it reads a difference of two "
               "chambers)", c->name, c->b);
      return 0;
    }
    given[k] = ""; /* accepted */
  }
  for (int k = 0; k < 5; ++k)
    if (given[k][0] || (k == 4 && c->own && !own_check)) {
      *port = k < 3 ? k : 2;
      if (*pd->nports)
        snprintf(why, n, "netlist.%s.%s: a %s takes no %s: a restriction names its ports "
                 "(\"open\": \"%s.%s\")", c->name, member[k], c->type, member[k], c->name,
                 pd->ports[0].name);
      else
        snprintf(why, n, "netlist.%s.%s: a %s takes no %s (it sets no opening)", c->name,
                 member[k], c->type, member[k]);
      return 0;
    }
  *port = -1;
  if (!(pd->levels & (p->control.level == PNEU_LEVEL_CIRCUIT ? PNEU_PART_CIRCUIT
                                                             : PNEU_PART_PROGRAM))) {
    snprintf(why, n, "netlist.%s: a %s is a part of the %s level (control.level is %s)", c->name,
             c->type, p->control.level == PNEU_LEVEL_CIRCUIT ? "program" : "circuit",
             p->control.level == PNEU_LEVEL_CIRCUIT ? "circuit" : "program");
    return 0;
  }
  if (!fits(pd, p->control.level, pneu_strategy_proportional(p->control.strategy))) {
    snprintf(why, n, "netlist.%s: a %s %s", c->name, c->type, pd->needs);
    return 0;
  }
  for (int j = 0; (pd->role == PNEU_PART_CONTROLLER || pd->role == PNEU_PART_PRESSURE_SENSOR) &&
                  j < i; ++j) {
    const pneu_comp_type *tj = pneu_comp_type_find(d->c[j].type);
    if (tj && tj->part && tj->part->role == pd->role) {
      if (pd->role == PNEU_PART_CONTROLLER)
        snprintf(why, n, "netlist.%s: a second controller (\"%s\" is one); the engine has "
                 "one PLC", c->name, d->c[j].name);
      else
        snprintf(why, n, "netlist.%s: a second %s (\"%s\" is one); the PLC reads one",
                 c->name, c->type, d->c[j].name);
      return 0;
    }
  }
  return 1;
}

/* The article's name of a part of type t at any level or strategy ("" if it has none). */
static const char *article_name(const pneu_comp_type *t) {
  const pneu_component_def *a = article_part(t, PNEU_LEVEL_PROGRAM, 0);
  if (!a) a = article_part(t, PNEU_LEVEL_CIRCUIT, 0);
  if (!a) a = article_part(t, PNEU_LEVEL_PROGRAM, 1);
  return a ? a->name : "";
}

int pneu_netlist_source_info(int i, pneu_netlist_source *out) {
  for (int k = 0; k < pneu_comp_type_count(); ++k) {
    const pneu_comp_type *t = pneu_comp_type_at(k);
    if (!t->part) continue;
    if (i < (int)*t->part->nports) {
      if (out) {
        const pneu_part_port *pt = &t->part->ports[i];
        *out = (pneu_netlist_source){t->name, pt->name, pt->label, article_name(t),
                                     t->part->label};
      }
      return 1;
    }
    i -= (int)*t->part->nports;
  }
  return 0;
}
