/*
 * The public read-only netlist description (include/pneudrive/netlist.h), built from the
 * engine's own tables: the chambers, reservoirs and restrictions are read from the gas network
 * of the circuit (pneu_circuit.net, the one edge table the RHS and the Jacobian use), the
 * opening sources from each edge's `via`, the parts that set openings (distributors, jet sensor,
 * PLC) from the netlist's parts and their types' descriptors (parts.h: labels, ports, spools),
 * the bodies, brake and the pressure sensor from the circuit's level and brake type. Nothing
 * here is used by the simulation.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "circuit/circuit.h"
#include "circuit/parts.h"
#include "circuit/sources.h"
#include "circuit/types.h"
#include "pneudrive/netlist.h"

/* every node and edge of the gas network (a line's cells and faces too) and the engine's parts:
 * the bodies, brake, PLC, sensors, distributors and spools (48 and 128 cut examples/
 * long_stroke.json's description before its carriage) */
#define NL_MAX_COMP (PNEU_NET_MAX_NODES + PNEU_NET_MAX_EDGES + 16)
#define NL_MAX_VALUES 8
#define NL_MAX_PORTS 8
#define NL_MAX_LINKS (3 * PNEU_NET_MAX_EDGES + 64)

typedef struct nl_comp {
  const char *type;
  const pneu_netlist_look *look; /* the type's (types.c), static */
  /* copies: the description outlives the circuit it was built from */
  char name[PNEU_NETLIST_NAME + 24], label[96];
  int nvalues, nports;
  pneu_netlist_value values[NL_MAX_VALUES];
  pneu_netlist_port ports[NL_MAX_PORTS];
} nl_comp;

struct pneu_netlist {
  int n, nlinks;
  nl_comp comp[NL_MAX_COMP];
  pneu_netlist_link link[NL_MAX_LINKS];
};

static int add_comp(pneu_netlist *nl, const char *type, const char *name, const char *label) {
  if (nl->n >= NL_MAX_COMP) return -1;
  nl_comp *c = &nl->comp[nl->n];
  memset(c, 0, sizeof *c);
  c->type = type;
  const pneu_comp_type *t = pneu_comp_type_describe(type);
  c->look = t ? &t->look : NULL;
  snprintf(c->name, sizeof c->name, "%s", name);
  snprintf(c->label, sizeof c->label, "%s", label);
  return nl->n++;
}

/* Component i takes its type's other look (a moving wall, an exhaust). */
static void alt_look(pneu_netlist *nl, int i) {
  const pneu_comp_type *t = i >= 0 ? pneu_comp_type_describe(nl->comp[i].type) : NULL;
  if (t && t->alt.shape[0]) nl->comp[i].look = &t->alt;
}

static void add_value(pneu_netlist *nl, int i, const char *key, double value, const char *unit) {
  if (i < 0) return;
  nl_comp *c = &nl->comp[i];
  if (c->nvalues < NL_MAX_VALUES)
    c->values[c->nvalues++] = (pneu_netlist_value){key, value, unit};
}

/* Index of port `name` of component i, added if new. */
static int port(pneu_netlist *nl, int i, const char *name, pneu_netlist_port_kind kind) {
  if (i < 0) return -1;
  nl_comp *c = &nl->comp[i];
  for (int k = 0; k < c->nports; ++k)
    if (strcmp(c->ports[k].name, name) == 0) return k;
  if (c->nports >= NL_MAX_PORTS) return -1;
  c->ports[c->nports] = (pneu_netlist_port){name, kind};
  return c->nports++;
}

/* Join port pa of a to port pb of b (ports created as needed). */
static void join(pneu_netlist *nl, int a, const char *pa, int b, const char *pb,
                 pneu_netlist_port_kind kind) {
  if (a < 0 || b < 0 || nl->nlinks >= NL_MAX_LINKS) return;
  const int ka = port(nl, a, pa, kind), kb = port(nl, b, pb, kind);
  if (ka < 0 || kb < 0) return;
  nl->link[nl->nlinks++] = (pneu_netlist_link){a, ka, b, kb};
}

static void restriction_values(pneu_netlist *nl, int i, const pneu_restriction *r) {
  switch (r->law) {
    case PNEU_FLOW_ISO6358:
      add_value(nl, i, "C", r->C, "m^3/(s.Pa)");
      add_value(nl, i, "b", r->b, "1");
      break;
    case PNEU_FLOW_NOZZLE:
      add_value(nl, i, "d", r->d, "m");
      add_value(nl, i, "cd", r->cd, "1");
      break;
    case PNEU_FLOW_QUADRATIC:
    default:
      add_value(nl, i, "d", r->d, "m");
      add_value(nl, i, "xi", r->xi, "1");
      break;
  }
}

/* The part of the netlist called the part of source "PART.PORT" and *port its port, NULL if the
 * source is no part's port. */
static const pneu_part_ref *source_part(const pneu_part_ref *parts, int nparts, const char *src,
                                        const pneu_part_port **port) {
  const char *dot = src ? strrchr(src, '.') : NULL;
  for (int i = 0; dot && i < nparts; ++i)
    if (strlen(parts[i].name) == (size_t)(dot - src) &&
        strncmp(parts[i].name, src, (size_t)(dot - src)) == 0) {
      *port = pneu_part_find_port(parts[i].type->part, dot + 1);
      return *port ? &parts[i] : NULL;
    }
  return NULL;
}

/* A restriction's label: its opening source's port's (whatever its name), else its name. */
static const char *edge_label(const pneu_circuit *c, const pneu_part_ref *parts, int nparts,
                              const pneu_edge *ed) {
  const int i = pneu_net_def_find(&c->p.netlist, ed->name);
  const pneu_part_port *port = NULL;
  if (i >= 0 && source_part(parts, nparts, c->p.netlist.c[i].open, &port)) return port->label;
  return ed->name;
}

/* A chamber's label: its role's (whatever its name), else its name. */
static const char *chamber_label(const pneu_circuit *c, const pneu_node *nd) {
  static const char *const label[PNEU_ROLE_COUNT] = {
      [PNEU_ROLE_SIDE1] = "ПЦ1 chamber 1, P1 (eq. 12)",
      [PNEU_ROLE_SIDE2] = "ПЦ1 chamber 2, P2 (eq. 13)",
      [PNEU_ROLE_SENSOR1] = "СА nozzle line 1, P3 (eq. 14)",
      [PNEU_ROLE_SENSOR2] = "СА nozzle line 2, P4 (eq. 15)",
      [PNEU_ROLE_BRAKE] = "control channel and brake chambers, P5 (eq. 16)",
      [PNEU_ROLE_PILOT] = "Р3 pilot channel, P_y (eq. 19)"};
  for (int r = 0; r < PNEU_ROLE_COUNT; ++r)
    if (c->role_ip[r] >= 0 && c->role_ip[r] == nd->ch.ip) return label[r];
  return nd->name;
}

static void spool_values(pneu_netlist *nl, int i, const pneu_spool_params *s, int em) {
  add_value(nl, i, "mass", s->mass, "kg");
  add_value(nl, i, "spring", s->spring, "N/m");
  add_value(nl, i, "preload", s->preload, "N");
  add_value(nl, i, "stroke", s->stroke, "m");
  if (em)
    add_value(nl, i, "F_em", s->F_em, "N");
  else
    add_value(nl, i, "area", s->area, "m^2");
}

/* The description's component of the chamber whose pressure is state ip, -1 if none. */
static int chamber_comp(const pneu_circuit *c, const int *node_comp, int ip) {
  for (int i = 0; i < c->net.nnodes; ++i)
    if (c->net.node[i].kind == PNEU_NODE_CHAMBER && c->net.node[i].ch.ip == ip) return node_comp[i];
  return -1;
}

/* A body (parameters bp, position state ix) and the chambers whose walls it moves. */
static int add_body(pneu_netlist *nl, const pneu_circuit *c, const int *node_comp, int k) {
  const pneu_net *net = &c->net;
  const pneu_cbody *cb = &c->body[k];
  const pneu_carriage_params *bp = pneu_circuit_bodyp(c, k);
  const int ix = cb->ix;
  const int b = add_comp(nl, "body", cb->name, k == 0 ? "ПЦ1 carriage (eq. 1)" : "body (eq. 1)");
  add_value(nl, b, "mass", bp->mass, "kg");
  add_value(nl, b, "area", cb->S, "m^2");
  add_value(nl, b, "k_visc", bp->k_visc, "N.s/m");
  add_value(nl, b, "F_coulomb", bp->F_coulomb, "N");
  add_value(nl, b, "F_ext", bp->F_ext, "N");
  add_value(nl, b, "stroke", cb->stroke, "m");
  for (int i = 0; i < net->nnodes; ++i) {
    const pneu_node *nd = &net->node[i];
    if (nd->kind != PNEU_NODE_CHAMBER || nd->ch.ix != ix) continue;
    join(nl, node_comp[i], "wall", b, nd->ch.law == PNEU_VOL_SIDE_LO ? "piston1" : "piston2",
         PNEU_NETLIST_PORT_MECH);
    if (b >= 0) alt_look(nl, node_comp[i]);
  }
  return b;
}

static void build(pneu_netlist *nl, const pneu_circuit *c) {
  const pneu_params *p = &c->p;
  const pneu_net *net = &c->net;
  const int circuit = p->control.level == PNEU_LEVEL_CIRCUIT;
  const pneu_netlist_port_kind GAS = PNEU_NETLIST_PORT_GAS, MECH = PNEU_NETLIST_PORT_MECH;
  const pneu_netlist_port_kind SIG = PNEU_NETLIST_PORT_SIGNAL;
  int node_comp[PNEU_NET_MAX_NODES];
  pneu_part_ref parts[PNEU_NETLIST_MAX];
  const int nparts = pneu_parts_list(p, &p->netlist, parts, PNEU_NETLIST_MAX);
  /* the gas network, from the engine's tables */
  for (int i = 0; i < net->nnodes; ++i) {
    const pneu_node *nd = &net->node[i];
    /* a reservoir's label by its role: the atmosphere, a supply at the drive's p_м, another */
    const char *res_label = i == c->node_amb             ? "atmosphere p_a"
                            : nd->p == p->gas.p_supply ? "БПВ supply P_м"
                                                       : nd->name;
    const int k = add_comp(nl, nd->kind == PNEU_NODE_RESERVOIR ? "reservoir" : "chamber",
                           nd->name, nd->kind == PNEU_NODE_RESERVOIR ? res_label : chamber_label(c, nd));
    node_comp[i] = k;
    (void)port(nl, k, "gas", GAS);
    if (nd->kind == PNEU_NODE_RESERVOIR) {
      add_value(nl, k, "p", nd->p, "Pa");
      add_value(nl, k, "T", nd->T, "K");
      if (!(nd->p > c->p_amb)) alt_look(nl, k); /* an exhaust to atmosphere */
      continue;
    }
    switch (nd->ch.law) {
      case PNEU_VOL_SIDE_LO:
      case PNEU_VOL_SIDE_HI:
        add_value(nl, k, "area", nd->ch.area, "m^2");
        add_value(nl, k, "dead_length", nd->ch.x0, "m");
        break;
      case PNEU_VOL_PLUNGER:
        add_value(nl, k, "volume", nd->ch.W0, "m^3");
        add_value(nl, k, "plunger_area", nd->ch.area, "m^2");
        break;
      case PNEU_VOL_FIXED:
      default:
        add_value(nl, k, "volume", nd->ch.W0, "m^3");
        break;
    }
  }
  int edge_comp[PNEU_NET_MAX_EDGES];
  for (int e = 0; e < net->nedges; ++e) {
    const pneu_edge *ed = &net->edge[e];
    const int k = add_comp(nl, ed->type ? ed->type : "restriction", ed->name,
                           edge_label(c, parts, nparts, ed));
    edge_comp[e] = k;
    if (ed->ops->flow_is_state) { /* a line's face (line.c) */
      add_value(nl, k, "length", ed->face.length, "m");
      add_value(nl, k, "d", ed->face.d, "m");
    } else {
      restriction_values(nl, k, pneu_net_restriction(p, ed));
    }
    join(nl, k, "a", node_comp[ed->a], "gas", GAS);
    join(nl, k, "b", node_comp[ed->b], "gas", GAS);
    (void)port(nl, k, "open", SIG);
  }
  /* bodies: the carriage, then the further ones; each the walls of its chambers */
  int body_comp[PNEU_MAX_BODIES];
  for (int k = 0; k < c->nbodies; ++k) body_comp[k] = add_body(nl, c, node_comp, k);
  for (int k = 0; k < c->nbrakes; ++k) { /* the brakes, each on its channel and its pad's body */
    const pneu_cbrake *br = &c->brake[k];
    const pneu_brake_params *bp = pneu_circuit_brakep(c, k);
    const int spring = bp->type == PNEU_BRAKE_SPRING;
    const int P5 = chamber_comp(c, node_comp, br->ip); /* the brake's chamber */
    const int brake = add_comp(nl, "brake", br->name,
                               spring ? "ПЦ2/ПЦ3 spring-applied brake (eqs. 2-3)"
                                      : "ПЦ2/ПЦ3 pressure-applied brake (listing)");
    add_value(nl, brake, "bore", bp->bore, "m");
    if (spring) {
      add_value(nl, brake, "mu", bp->mu, "1");
      add_value(nl, brake, "spring_rate", bp->spring_rate, "N/m");
      add_value(nl, brake, "piston_mass", bp->piston_mass, "kg");
      join(nl, P5, "wall", brake, "piston", MECH);
      if (brake >= 0) alt_look(nl, P5);
    } else {
      add_value(nl, brake, "k_t", bp->k_t, "1");
      add_value(nl, brake, "p_engage", bp->p_engage, "Pa");
      join(nl, brake, "chamber", P5, "gas", GAS);
    }
    join(nl, brake, "pad", body_comp[br->body], "brake", MECH);
  }
  /* the parts that set openings (the netlist's, its types' descriptors): the controller, the
   * jet sensor, the distributors; program level: each distributor follows the PLC's command,
   * circuit level: its spool */
  int part_comp[PNEU_NETLIST_MAX], plc = -1;
  for (int i = 0; i < nparts; ++i) {
    const pneu_part_desc *pd = parts[i].type->part;
    part_comp[i] = -1;
    if (pd->role == PNEU_PART_PRESSURE_SENSOR) continue; /* after them (below) */
    const int k = add_comp(nl, parts[i].type->name, parts[i].name, pd->label);
    part_comp[i] = k;
    if (pd->role == PNEU_PART_CONTROLLER && plc < 0) plc = k;
  }
  for (int i = 0; i < nparts; ++i) {
    const pneu_part_desc *pd = parts[i].type->part;
    const int k = part_comp[i];
    switch (pd->role) {
      case PNEU_PART_CONTROLLER:
        if (circuit) {
          add_value(nl, k, "dp_slow", p->control.dp_slow, "Pa");
          add_value(nl, k, "dp_brake", p->control.dp_brake, "Pa");
        } else {
          add_value(nl, k, "x_slow", p->control.x_slow, "m");
          add_value(nl, k, "x_brake", p->control.x_brake, "m");
          add_value(nl, k, "x_close", p->control.x_close, "m");
        }
        break;
      case PNEU_PART_JET_SENSOR:
        add_value(nl, k, "line_length", p->sensor.line_length, "m");
        join(nl, k, "x", body_comp[pneu_part_body(&p->netlist, parts[i].index)], "x", MECH);
        break;
      case PNEU_PART_PRESSURE_SENSOR:
      case PNEU_PART_DISTRIBUTOR:
      default:
        break;
    }
    for (size_t j = 0; j < *pd->nports; ++j) (void)port(nl, k, pd->ports[j].name, SIG);
  }
  for (int i = 0; i < nparts; ++i) { /* the pressure sensor: the chambers its ports name */
    if (parts[i].type->part->role != PNEU_PART_PRESSURE_SENSOR) continue;
    const int dd = add_comp(nl, parts[i].type->name, parts[i].name, parts[i].type->part->label);
    join(nl, dd, "in+", chamber_comp(c, node_comp, c->dd_ip[0]), "gas", GAS);
    join(nl, dd, "in-", chamber_comp(c, node_comp, c->dd_ip[1]), "gas", GAS);
    join(nl, dd, "out", plc, "in", SIG);
  }
  if (!circuit) {
    join(nl, plc, "in", body_comp[c->ctl], "x", MECH); /* the listing switches on the coordinate */
  }
  /* the spools the parts own (spools.c): each moves its part's port of its name ("spool"); a
   * second one (Р2's drain device, eq. 20) throttles a port of it (an opening source of its
   * own, `via`) */
  if (circuit) {
    for (int i = 0; i < c->nspools; ++i) {
      const pneu_spool_def *sd = &c->spool_def[i];
      const pneu_spool_params *sp =
          (const pneu_spool_params *)(const void *)((const char *)p + sd->params_off);
      const int k = add_comp(nl, "body", sd->who, sd->decl->label ? sd->decl->label : sd->who);
      spool_values(nl, k, sp, sd->drive == PNEU_SPOOL_ELECTRIC);
      (void)port(nl, k, "x", MECH);
      for (int j = 0; j < nparts; ++j)
        if (strcmp(parts[j].name, sd->part) == 0)
          join(nl, k, "x", part_comp[j], sd->decl->name, MECH);
      if (sd->drive == PNEU_SPOOL_ELECTRIC) {
        join(nl, plc, "out", k, "drive", SIG);
      } else {
        join(nl, k, "face+", node_comp[c->spool_face[i][0]], "gas", GAS);
        join(nl, k, "face-", node_comp[c->spool_face[i][1]], "gas", GAS);
      }
    }
  } else {
    for (int j = 0; j < nparts; ++j)
      if (parts[j].type->part->role == PNEU_PART_DISTRIBUTOR)
        join(nl, plc, "out", part_comp[j], "command", SIG);
  }
  /* opening sources of the restrictions: the port of the part their "open" names, or the
   * output of what else sets them (the PLC, a spool) */
  for (int e = 0; e < net->nedges; ++e) {
    const int ci = pneu_net_def_find(&p->netlist, net->edge[e].name);
    const pneu_part_port *pp = NULL;
    const pneu_part_ref *own =
        ci >= 0 ? source_part(parts, nparts, p->netlist.c[ci].open, &pp) : NULL;
    for (int v = 0; v < 2; ++v) {
      const char *via = net->edge[e].via[v];
      if (!via) continue;
      const int src = pneu_netlist_find(nl, via);
      if (src < 0) continue;
      const pneu_comp_type *st = pneu_comp_type_describe(nl->comp[src].type);
      const char *sport = own && strcmp(own->name, via) == 0 ? pp->name
                          : st && st->out_port               ? st->out_port
                                                             : "x";
      join(nl, edge_comp[e], "open", src, sport, SIG);
    }
  }
}

pneu_status pneu_netlist_create(pneu_netlist **out, const pneu_params *p, pneu_error *err) {
  if (!out || !p) return pneu_error_set(err, PNEU_EINVAL, "pneu_netlist_create: NULL argument");
  *out = NULL;
  pneu_status st = pneu_params_validate(p, err);
  if (st != PNEU_OK) return st;
  pneu_circuit *c = malloc(sizeof *c);
  pneu_netlist *nl = calloc(1, sizeof *nl);
  if (!c || !nl) {
    free(c);
    free(nl);
    return pneu_error_set(err, PNEU_ENOMEM, "pneu_netlist_create: out of memory");
  }
  pneu_circuit_init(c, p);
  build(nl, c);
  free(c);
  *out = nl;
  return PNEU_OK;
}

void pneu_netlist_destroy(pneu_netlist *nl) { free(nl); }

int pneu_netlist_count(const pneu_netlist *nl) { return nl ? nl->n : 0; }

static const nl_comp *comp(const pneu_netlist *nl, int i) {
  return nl && i >= 0 && i < nl->n ? &nl->comp[i] : NULL;
}

int pneu_netlist_find(const pneu_netlist *nl, const char *name) {
  for (int i = 0; nl && name && i < nl->n; ++i)
    if (strcmp(nl->comp[i].name, name) == 0) return i;
  return -1;
}

const char *pneu_netlist_type(const pneu_netlist *nl, int i) {
  const nl_comp *c = comp(nl, i);
  return c ? c->type : NULL;
}

const char *pneu_netlist_name(const pneu_netlist *nl, int i) {
  const nl_comp *c = comp(nl, i);
  return c ? c->name : NULL;
}

const char *pneu_netlist_label(const pneu_netlist *nl, int i) {
  const nl_comp *c = comp(nl, i);
  return c ? c->label : NULL;
}

int pneu_netlist_value_count(const pneu_netlist *nl, int i) {
  const nl_comp *c = comp(nl, i);
  return c ? c->nvalues : 0;
}

pneu_status pneu_netlist_get_value(const pneu_netlist *nl, int i, int k, pneu_netlist_value *out) {
  const nl_comp *c = comp(nl, i);
  if (!c || !out || k < 0 || k >= c->nvalues) return PNEU_EINVAL;
  *out = c->values[k];
  return PNEU_OK;
}

int pneu_netlist_port_count(const pneu_netlist *nl, int i) {
  const nl_comp *c = comp(nl, i);
  return c ? c->nports : 0;
}

pneu_status pneu_netlist_get_port(const pneu_netlist *nl, int i, int k, pneu_netlist_port *out) {
  const nl_comp *c = comp(nl, i);
  if (!c || !out || k < 0 || k >= c->nports) return PNEU_EINVAL;
  *out = c->ports[k];
  return PNEU_OK;
}

const pneu_netlist_look *pneu_netlist_get_look(const pneu_netlist *nl, int i) {
  const nl_comp *c = comp(nl, i);
  return c ? c->look : NULL;
}

int pneu_netlist_link_count(const pneu_netlist *nl) { return nl ? nl->nlinks : 0; }

pneu_status pneu_netlist_get_link(const pneu_netlist *nl, int k, pneu_netlist_link *out) {
  if (!nl || !out || k < 0 || k >= nl->nlinks) return PNEU_EINVAL;
  *out = nl->link[k];
  return PNEU_OK;
}
