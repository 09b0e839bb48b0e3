/*
 * Pressure-switched paths (lift.h): the machinery the pressure regulator and the quick-exhaust
 * valve share. Each restriction that follows such a port ("open": "REG.P_A") reads a path of
 * the circuit: its two nodes, its σ, p_off and width w (from its part's file), one indicator
 *     g = σ·(p_x - p_y) - p_off
 * located by the solver, and its mode (open while g > 0). Its opening, while open,
 *     u = g/(g + w),  du/dp_x = σ·w/(g + w)²,  du/dp_y = -σ·w/(g + w)²
 * (circuit.c, PNEU_SIG_LIFT), 0 while shut: no if on the pressures in the derivatives, and u = 0
 * at the switch, so the flow is continuous there.
 */
#include <stdio.h>
#include <string.h>

#include "circuit/circuit.h"
#include "circuit/dirvalve.h"
#include "circuit/lift.h"
#include "circuit/types.h"

static const pneu_lift_kind *const kinds[] = {&pneu_regulator_kind, &pneu_quick_exhaust_kind,
                                              &pneu_pilot_check_kind};

const pneu_lift_kind *pneu_lift_kind_of(const pneu_part_desc *pd) {
  for (size_t i = 0; pd && i < sizeof kinds / sizeof kinds[0]; ++i)
    if (kinds[i]->desc == pd) return kinds[i];
  return NULL;
}

pneu_factor pneu_lift_factor(int comp, int path) {
  /* arg: the component until the circuit numbers the path; scale: the port */
  return (pneu_factor){.kind = PNEU_SIG_LIFT, .arg = comp, .scale = path, .ix = -1};
}

int pneu_lift_check(const pneu_params *p, const pneu_netlist_def *d, int i, char *why, size_t n,
                    int *port) {
  (void)p;
  const pneu_component_def *c = &d->c[i];
  const pneu_comp_type *t = pneu_comp_type_find(c->type);
  const pneu_lift_kind *k = pneu_lift_kind_of(t->part);
  *port = 2;
  if (!pneu_part_paths_only(c, t, why, n)) return 0;
  int before = 0;
  for (int j = 0; j < i; ++j) {
    const pneu_comp_type *tj = pneu_comp_type_find(d->c[j].type);
    if (tj && tj->part && pneu_lift_kind_of(tj->part)) ++before;
  }
  if (2 * (before + 1) > PNEU_MAX_LIFTS) { /* two paths each */
    *port = -1;
    snprintf(why, n, "netlist.%s: more than %d regulators and quick-exhaust valves", c->name,
             PNEU_MAX_LIFTS / 2);
    return 0;
  }
  const char *given[2] = {c->a, c->b};
  const char *const what[2] = {k->what[0], k->what[1]};
  for (int j = 0; j < 2; ++j) {
    const char *pn = j ? "b" : "a";
    *port = j;
    if (j >= k->nports) {
      if (!given[j][0]) continue;
      snprintf(why, n, "netlist.%s.b: a %s has one gas port (a)", c->name, c->type);
      return 0;
    }
    const int m = given[j][0] ? pneu_net_def_find(d, given[j]) : -1;
    const int kind = m >= 0 ? pneu_comp_kind_of(d->c[m].type) : -1;
    if (kind != PNEU_COMP_CHAMBER && kind != PNEU_COMP_RESERVOIR) {
      if (!given[j][0])
        snprintf(why, n, "netlist.%s.%s: port joined to nothing: a %s's port %s names %s",
                 c->name, pn, c->type, pn, what[j]);
      else
        snprintf(why, n, "netlist.%s.%s: joined to \"%s\", %s: a %s's port %s takes a chamber "
                 "or a reservoir", c->name, pn, given[j],
                 m >= 0 ? "which is no chamber" : "which is not a component", c->type, pn);
      return 0;
    }
  }
  if (k->nports == 2 && strcmp(c->a, c->b) == 0) {
    *port = 1;
    snprintf(why, n, "netlist.%s: joins \"%s\" to itself", c->name, c->a);
    return 0;
  }
  *port = -1;
  return 1;
}

void pneu_lift_init(pneu_circuit *c) {
  const pneu_netlist_def *d = &c->p.netlist;
  c->nlifts = 0;
  for (int e = 0; e < c->net.nedges; ++e)
    for (int j = 0; j < c->net.edge[e].open.nf; ++j) {
      pneu_factor *f = &c->net.edge[e].open.f[j];
      if (f->kind != PNEU_SIG_LIFT || f->ix >= 0) continue;
      const int comp = f->arg, path = (int)f->scale;
      const pneu_comp_type *t = pneu_comp_type_find(d->c[comp].type);
      pneu_lift_spec s;
      pneu_lift_kind_of(t->part)->spec(d, comp, path, &s);
      int k = 0; /* a path its edges share, unless it reads each edge's own pressures */
      while (k < c->nlifts && !(c->lift[k].comp == comp && c->lift[k].path == path &&
                                c->lift[k].edge == (s.own ? e : -1)))
        ++k;
      if (k == c->nlifts) { /* a path no edge read before */
        if (c->nlifts >= PNEU_MAX_LIFTS) continue; /* bounded by the check */
        pneu_lift *l = &c->lift[c->nlifts++];
        *l = (pneu_lift){.comp = comp, .path = path, .edge = s.own ? e : -1, .sg = s.sg,
                         .off = s.off, .w = s.w};
        l->x = s.own ? c->net.edge[e].a : s.x ? pneu_net_find_node(&c->net, s.x) : -1;
        l->y = s.own ? c->net.edge[e].b : s.y ? pneu_net_find_node(&c->net, s.y) : -1;
        if (s.own)
          snprintf(l->name, sizeof l->name, "%s", c->net.edge[e].name);
        else
          snprintf(l->name, sizeof l->name, "%s.%s", d->c[comp].name, t->part->ports[path].name);
      }
      f->arg = k;
      f->ix = 0; /* numbered */
    }
}

int pneu_lift_alloc_roots(pneu_circuit *c, int n) {
  for (int k = 0; k < c->nlifts; ++k) c->lift[k].root = n++;
  return n;
}

static double pressure(const pneu_circuit *c, const double *y, int node) {
  if (node < 0) return c->p_amb;
  const pneu_node *nd = &c->net.node[node];
  return nd->kind == PNEU_NODE_CHAMBER ? y[nd->ch.ip] : nd->p;
}

double pneu_lift_g(const pneu_circuit *c, int k, const double *y) {
  const pneu_lift *l = &c->lift[k];
  return l->sg * (pressure(c, y, l->x) - pressure(c, y, l->y)) - l->off;
}

void pneu_lift_roots(const pneu_circuit *c, const double *y, double *g) {
  for (int k = 0; k < c->nlifts; ++k) g[c->lift[k].root] = pneu_lift_g(c, k, y);
}

int pneu_lift_handle(pneu_circuit *c, double t, double *y, const int *found, pneu_event *ev,
                     int n) {
  for (int k = 0; k < c->nlifts; ++k) {
    const int r = found[c->lift[k].root];
    if (!r) continue;
    c->m.lift.open[k] = r > 0;
    if (n >= PNEU_MAX_EVENTS_PER_STEP) continue;
    ev[n] = (pneu_event){.t = t, .kind = PNEU_EVENT_VALVE, .phase = c->m.plc.phase,
                         .x = y[c->L.x], .v = y[c->L.v]};
    snprintf(ev[n].what, sizeof ev[n].what, "%.40s %s", c->lift[k].name,
             r > 0 ? "opened" : "shut");
    ++n;
  }
  return n;
}

int pneu_lift_sync(pneu_circuit *c, const double *y, int *changed) {
  if (c->m.lift.started) return 0;
  for (int k = 0; k < c->nlifts; ++k) c->m.lift.open[k] = pneu_lift_g(c, k, y) > 0;
  c->m.lift.started = 1;
  (void)changed; /* the paths' modes change nothing the settling reads */
  return 0;
}

void pneu_lift_root_names(const pneu_circuit *c, char (*names)[64]) {
  for (int k = 0; k < c->nlifts; ++k)
    snprintf(names[c->lift[k].root], 64, "%.40s: poppet", c->lift[k].name);
}
