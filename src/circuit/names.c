/*
 * The names a netlist makes, checked (issue 23, item 4). A chamber's (and a line's cells' and
 * faces') states are FMI variables (with their derivatives "der(...)"), and every chamber's
 * pressure is a trace column, standard (p1_Pa ... py_Pa, read from the chambers of the roles) or
 * its own "p<name>_Pa" (circuit.c). The rules that make them (a role's chamber's state is its
 * standard column's p1 ... py, any other's "p" and the name in lower case; a column keeps only
 * the name's letters, digits and '_') can map two names onto one ("Д1" and "Ж1" both give
 * p__1_Pa; "1" gives the state p1 of chamber 1), or a chamber onto a standard column (a chamber
 * "y" that is not the pilot channel: py_Pa). The
 * check builds the circuit the engine would build and compares the names it made, so that the
 * rule is written once (circuit.c, line.c) and a clash is a located error at load time.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "circuit/circuit.h"

/* The component that made a state or node name: a chamber's own name, a line's cell "L.i" or
 * face "L:i". */
static int owner(const pneu_netlist_def *d, const char *name) {
  int i = pneu_net_def_find(d, name);
  if (i >= 0) return i;
  char buf[PNEU_NETLIST_NAME + 16];
  snprintf(buf, sizeof buf, "%s", name);
  char *cut = strrchr(buf, '.');
  char *face = strrchr(buf, ':');
  if (face && (!cut || face > cut)) cut = face;
  if (!cut) return -1;
  *cut = '\0';
  return pneu_net_def_find(d, buf);
}

/* The node or edge whose extra trace column k is (circuit.c). */
static const char *extra_name(const pneu_circuit *c, int k) {
  if (c->extra_temp[k] == PNEU_EXTRA_SIGNAL) /* a named signal: its source's */
    return c->p.netlist.c[c->sig.src[c->sig.source[c->extra_node[k]]].comp].name;
  if (c->extra_temp[k] == PNEU_EXTRA_SPOOL) return c->spool_def[c->extra_node[k]].part;
  if (c->extra_temp[k] == PNEU_EXTRA_VALVE) return c->dirvalve[c->extra_node[k]].name;
  if (c->extra_temp[k] == PNEU_EXTRA_BODY_X || c->extra_temp[k] == PNEU_EXTRA_BODY_V)
    return c->body[c->extra_node[k]].name; /* a body's x, v (not the first's) */
  return c->extra_temp[k] == PNEU_EXTRA_FLOW ? c->net.edge[c->extra_node[k]].name
                                             : c->net.node[c->extra_node[k]].name;
}

/* The chamber (or line) whose state is s, for a message: its component's name. */
static const char *state_owner(const pneu_circuit *c, const pneu_netlist_def *d, int s) {
  for (int k = 0; k < PNEU_NET_MAX_CHAMBERS; ++k)
    if (c->state_buf[k][0][0] && c->state_ip[k] == s) {
      const int i = owner(d, c->state_buf[k][1]);
      return i >= 0 ? d->c[i].name : c->state_buf[k][1];
    }
  for (int f = 0; f < c->nfaces; ++f)
    if (c->state_name[s] == c->face_buf[f][0]) {
      const int i = owner(d, c->face_buf[f][1]);
      return i >= 0 ? d->c[i].name : c->face_buf[f][1];
    }
  for (int i = 0; i < c->nspools; ++i) /* a spool's: the part that owns it (spools.c) */
    if (c->state_name[s] == c->spool_def[i].xs || c->state_name[s] == c->spool_def[i].vs)
      return c->spool_def[i].part;
  return c->state_name[s]; /* x, v, the brake piston's: the engine's own */
}

#define FAIL(who_, ...)                                                                      \
  do {                                                                                      \
    if (bad) *bad = pneu_net_def_find(d, who_);                                             \
    st = pneu_error_set(err, PNEU_ECONSIST, __VA_ARGS__);                                   \
    goto done;                                                                              \
  } while (0)

pneu_status pneu_netlist_check_names(const pneu_params *p, const pneu_netlist_def *d,
                                     pneu_error *err, int *bad) {
  if (bad) *bad = -1;
  /* the parameters with netlist d: p itself when d is its own (every caller but a check of
   * another netlist), else a copy */
  const int own = d == &p->netlist;
  pneu_params *q = own ? NULL : malloc(sizeof *q);
  pneu_circuit *c = malloc(sizeof *c);
  pneu_column_info *cols = malloc(PNEU_COL_MAX * sizeof *cols);
  pneu_status st = PNEU_OK;
  if ((!own && !q) || !c || !cols) {
    st = pneu_error_set(err, PNEU_ENOMEM, "netlist: out of memory checking its names");
    goto done;
  }
  if (!own) {
    *q = *p;
    q->netlist = *d;
  }
  pneu_circuit_init(c, own ? p : q);
  if (c->nroots > PNEU_MAX_ROOTS) { /* the solver's indicator arrays */
    st = pneu_error_set(err, PNEU_ECONSIST, "netlist: %d event indicators, at most %d (fewer "
                        "check valves, relief valves or bodies)", c->nroots, PNEU_MAX_ROOTS);
    goto done;
  }
  /* states: FMI variables (their derivatives der(NAME) follow) */
  for (int j = 0; j < c->L.n; ++j)
    for (int i = 0; i < j; ++i)
      if (strcmp(c->state_name[i], c->state_name[j]) == 0) {
        const char *a = state_owner(c, d, i), *b = state_owner(c, d, j);
        FAIL(b, "netlist.%s: makes the state %s (an FMI variable), as %s does: rename one (a "
             "chamber's state is p and its name in lower case; a role's chamber's p1 ... p5, py)", b,
             c->state_name[j], a);
      }
  /* columns: CSV/MAT names and FMI output variables */
  const int n = pneu_circuit_columns(c, cols, PNEU_COL_MAX);
  for (int j = PNEU_COL_COUNT; j < n; ++j)
    for (int i = 0; i < j; ++i)
      if (strcmp(cols[i].name, cols[j].name) == 0) {
        const int ob = owner(d, extra_name(c, j - PNEU_COL_COUNT));
        const char *b = ob >= 0 ? d->c[ob].name : "?";
        const int oa = i >= PNEU_COL_COUNT
                           ? owner(d, extra_name(c, i - PNEU_COL_COUNT))
                           : -1;
        if (oa >= 0)
          FAIL(b, "netlist.%s: makes the trace column %s, as %s does: rename one (a column "
               "keeps the name's letters, digits and '_', other characters become '_')", b,
               cols[j].name, d->c[oa].name);
        FAIL(b, "netlist.%s: makes the trace column %s, a standard column: rename it", b,
             cols[j].name);
      }
done:
  free(cols);
  free(c);
  free(q);
  return st;
}
