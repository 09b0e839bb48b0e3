/*
 * The gas network's tables (netlist.h): creation from definitions, lookup, volume laws and
 * opening factors. The volume laws are those of eqs. (12)-(13) (cylinder sides) and (16) with
 * eqs. (2)-(3) (control channel with the brake pistons).
 */
#include "circuit/netlist.h"

#include "control/plc.h"

#include <string.h>

int pneu_net_add_reservoir(pneu_net *n, const char *name, double p, double T, double sig) {
  if (n->nnodes >= PNEU_NET_MAX_NODES) return -1;
  pneu_node *d = &n->node[n->nnodes];
  memset(d, 0, sizeof *d);
  d->name = name;
  d->kind = PNEU_NODE_RESERVOIR;
  d->p = p;
  d->T = T;
  d->sig = sig;
  d->iT = -1;
  d->ch.ip = d->ch.ix = d->ch.iv = -1;
  return n->nnodes++;
}

int pneu_net_add_chamber(pneu_net *n, const pneu_chamber_def *def) {
  if (n->nnodes >= PNEU_NET_MAX_NODES) return -1;
  pneu_node *d = &n->node[n->nnodes];
  memset(d, 0, sizeof *d);
  d->name = def->name;
  d->kind = PNEU_NODE_CHAMBER;
  d->ch = *def;
  d->iT = -1;
  return n->nnodes++;
}

int pneu_net_add_edge(pneu_net *n, const pneu_edge_def *def) {
  if (n->nedges >= PNEU_NET_MAX_EDGES) return -1;
  n->edge[n->nedges] = *def;
  return n->nedges++;
}

int pneu_net_find_node(const pneu_net *n, const char *name) {
  for (int i = 0; i < n->nnodes; ++i)
    if (strcmp(n->node[i].name, name) == 0) return i;
  return -1;
}

int pneu_net_find_edge(const pneu_net *n, const char *name) {
  for (int i = 0; i < n->nedges; ++i)
    if (strcmp(n->edge[i].name, name) == 0) return i;
  return -1;
}

double pneu_net_dW_dx(const pneu_chamber_def *ch) {
  switch (ch->law) {
    case PNEU_VOL_SIDE_LO:
    case PNEU_VOL_PLUNGER:
      return ch->area;
    case PNEU_VOL_SIDE_HI:
      return -ch->area;
    case PNEU_VOL_FIXED:
    default:
      return 0.0;
  }
}

pneu_factor pneu_factor_plc(pneu_plc_output out, int invert) {
  return (pneu_factor){.kind = PNEU_SIG_PLC, .invert = invert, .arg = (int)out, .ix = -1,
                       .plc_off = pneu_plc_output_offset(out)};
}

pneu_factor pneu_factor_signal(int sig, int invert) {
  return (pneu_factor){.kind = PNEU_SIG_SIGNAL, .invert = invert, .arg = sig, .ix = -1};
}

pneu_factor pneu_factor_spool(int ix, double stroke, int invert) {
  return (pneu_factor){.kind = PNEU_SIG_SPOOL, .invert = invert, .arg = ix, .scale = stroke,
                       .ix = -1};
}

pneu_factor pneu_factor_table(size_t table_off, int ix, double nominal_area) {
  return (pneu_factor){.kind = PNEU_SIG_TABLE, .table_off = table_off, .ix = ix,
                       .scale = nominal_area, .arg = -1};
}

pneu_opening_src pneu_open_shut(void) { return (pneu_opening_src){.nf = 0}; }

pneu_opening_src pneu_open1(pneu_factor a) { return (pneu_opening_src){.nf = 1, .f = {a}}; }

pneu_opening_src pneu_open2(pneu_factor a, pneu_factor b) {
  return (pneu_opening_src){.nf = 2, .f = {a, b}};
}
