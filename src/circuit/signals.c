/* Named signals on the circuit: the table, the bindings, the sources' indicators (signals.h). */
#include "circuit/signals.h"

#include <stdio.h>
#include <string.h>

#include "circuit/circuit.h"
#include "circuit/types.h"

int pneu_signals_collect(const pneu_params *p, const pneu_netlist_def *d, pneu_signals *s) {
  memset(s, 0, sizeof *s);
  int over = 0;
  for (int i = 0; i < d->n; ++i) {
    const pneu_comp_type *t = pneu_comp_type_find(d->c[i].type);
    const pneu_signal_ops *ops = t ? t->signal : NULL;
    if (!ops || !ops->outputs) continue;
    if (s->nsrc >= PNEU_MAX_SIGNAL_SOURCES) {
      over = 1;
      break;
    }
    pneu_signal_out out[PNEU_MAX_SIGNALS];
    const int k = ops->outputs(p, d, i, out, PNEU_MAX_SIGNALS);
    pneu_signal_src *src = &s->src[s->nsrc];
    *src = (pneu_signal_src){.comp = i, .ops = ops, .first = s->n, .slot = s->nsrc};
    src->nroots = ops->nroots ? ops->nroots(p, d, i) : 0;
    if (src->nroots > PNEU_SIGNAL_MAX_ROOTS) {
      over = 1;
      src->nroots = PNEU_SIGNAL_MAX_ROOTS;
    }
    s->nroots += src->nroots;
    for (int j = 0; j < k; ++j) {
      if (s->n >= PNEU_MAX_SIGNALS) {
        over = 1;
        break;
      }
      snprintf(s->name[s->n], sizeof s->name[0], "%.23s.%.15s", d->c[i].name, out[j].name);
      s->init[s->n] = out[j].init;
      s->source[s->n++] = s->nsrc;
      ++src->n;
    }
    ++s->nsrc;
  }
  return over ? -1 : s->n;
}

int pneu_signal_one_root(const pneu_params *p, const pneu_netlist_def *d, int i) {
  (void)p, (void)d, (void)i;
  return 1;
}

int pneu_signal_find(const pneu_signals *s, const char *name) {
  for (int i = 0; name && i < s->n; ++i)
    if (strcmp(s->name[i], name) == 0) return i;
  return -1;
}

const char *pneu_signal_names(const pneu_signals *s, char *buf, size_t n) {
  size_t len = 0;
  if (n) buf[0] = '\0';
  for (int i = 0; i < s->n && len < n; ++i) {
    const int w = snprintf(buf + len, n - len, "%s%s", len ? ", " : "", s->name[i]);
    if (w < 0) break;
    len += (size_t)w;
  }
  if (n && !buf[0]) snprintf(buf, n, "none");
  return buf;
}

int pneu_signal_input_index(const pneu_comp_type *t, const char *name) {
  const char *const *in = t && t->signal ? t->signal->inputs : NULL;
  for (int k = 0; in && in[k] && k < PNEU_COMP_INPUTS; ++k)
    if (strcmp(in[k], name) == 0) return k;
  return -1;
}

/* The inputs of type t, ", "-separated, into buf (size n). */
static const char *input_names(const pneu_comp_type *t, char *buf, size_t n) {
  size_t len = 0;
  if (n) buf[0] = '\0';
  const char *const *in = t->signal ? t->signal->inputs : NULL;
  for (int k = 0; in && in[k] && k < PNEU_COMP_INPUTS && len < n; ++k) {
    const int w = snprintf(buf + len, n - len, "%s%s", len ? ", " : "", in[k]);
    if (w < 0) break;
    len += (size_t)w;
  }
  if (n && !buf[0]) snprintf(buf, n, "none");
  return buf;
}

int pneu_signals_check(const pneu_params *p, const pneu_netlist_def *d, char *why, size_t n,
                       int *bad, int *port) {
  pneu_signals local;
  pneu_signals *sp = &local;
  *bad = -1;
  *port = -1;
  if (pneu_signals_collect(p, d, sp) < 0) {
    snprintf(why, n, "netlist: more than %d signals, %d signal sources or %d indicators of one "
             "source", PNEU_MAX_SIGNALS, PNEU_MAX_SIGNAL_SOURCES, PNEU_SIGNAL_MAX_ROOTS);
    return 0;
  }
  char list[1024];
  for (int i = 0; i < d->n; ++i) {
    const pneu_comp_type *t = pneu_comp_type_find(d->c[i].type);
    if (!t) continue;
    const pneu_signal_ops *ops = t->signal;
    int nin = 0;
    while (ops && ops->inputs && nin < PNEU_COMP_INPUTS && ops->inputs[nin]) ++nin;
    for (int k = 0; k < PNEU_COMP_INPUTS; ++k) {
      const char *bound = d->c[i].in[k];
      const int declared = k < nin;
      if (!bound[0] && !declared) continue;
      *bad = i;
      *port = 3;
      if (bound[0] && !declared) {
        snprintf(why, n, "netlist.%s.in: a %s has %s signal input%s (known: %s)", d->c[i].name,
                 d->c[i].type, t->signal && t->signal->inputs ? "no such" : "no",
                 t->signal && t->signal->inputs ? "" : "s", input_names(t, list, sizeof list));
        return 0;
      }
      if (!bound[0] && ops->inputs_optional) continue;
      if (!bound[0]) {
        snprintf(why, n, "netlist.%s.in: input %s of the %s is driven by no signal (bind it: "
                 "\"in\": {\"%s\": \"SOURCE.OUTPUT\"}; signals: %s)", d->c[i].name,
                 t->signal->inputs[k], d->c[i].type, t->signal->inputs[k],
                 pneu_signal_names(sp, list, sizeof list));
        return 0;
      }
      if (pneu_signal_find(sp, bound) < 0) {
        snprintf(why, n, "netlist.%s.in.%s: no signal \"%s\" (known: %s)", d->c[i].name,
                 t->signal->inputs[k], bound, pneu_signal_names(sp, list, sizeof list));
        return 0;
      }
    }
    *bad = -1;
    *port = -1;
    if (ops && ops->check && !ops->check(p, d, i, sp, why, n, port)) {
      *bad = i;
      return 0;
    }
    if (t->kind == PNEU_COMP_SIGNAL && ops && !ops->check) { /* a source of no ports */
      const pneu_component_def *c = &d->c[i];
      const char *given[] = {c->a, c->b, c->open, c->volume};
      const char *member[] = {"a", "b", "open", "volume"};
      for (int k = 0; k < 4; ++k)
        if (given[k][0]) {
          *bad = i;
          *port = k < 2 ? k : 2;
          snprintf(why, n, "netlist.%s.%s: a %s takes no %s (its signals are \"%s.OUTPUT\": "
                   "a restriction's \"open\" or a part's \"in\" names them)", c->name,
                   member[k], c->type, member[k], c->name);
          return 0;
        }
    }
  }
  return 1;
}

int pneu_signals_build(pneu_circuit *c, int first) {
  pneu_signals *s = &c->sig;
  (void)pneu_signals_collect(&c->p, &c->p.netlist, s); /* the check bounds them */
  int r = first;
  for (int k = 0; k < s->nsrc; ++k) {
    s->src[k].root = r;
    r += s->src[k].nroots;
    if (s->src[k].ops->build) s->src[k].ops->build(c, &s->src[k]);
  }
  const pneu_netlist_def *d = &c->p.netlist;
  s->plc = -1;
  for (int i = 0; i < PNEU_NETLIST_MAX; ++i)
    for (int k = 0; k < PNEU_COMP_INPUTS; ++k) {
      s->input[i][k] = i < d->n ? pneu_signal_find(s, d->c[i].in[k]) : -1;
      const pneu_comp_type *t = i < d->n ? pneu_comp_type_find(d->c[i].type) : NULL;
      if (s->input[i][k] >= 0 && t && t->part && t->part->role == PNEU_PART_CONTROLLER)
        s->plc = i;
    }
  return r;
}

void pneu_signals_start(pneu_circuit *c, double t) {
  for (int i = 0; i < c->sig.n; ++i) c->m.sig.value[i] = c->sig.init[i];
  for (int k = 0; k < c->sig.nsrc; ++k) {
    c->m.sig.state[k] = 0;
    c->m.sig.t_enter[k] = t;
    if (c->sig.src[k].ops->start) c->sig.src[k].ops->start(c, &c->sig.src[k], t);
  }
}

void pneu_signals_roots(const pneu_circuit *c, double t, const double *y, double *g) {
  for (int k = 0; k < c->sig.nsrc; ++k) {
    const pneu_signal_src *s = &c->sig.src[k];
    if (s->nroots > 0) s->ops->roots(c, s, t, y, g + s->root);
  }
}

int pneu_signals_fire(pneu_circuit *c, double t, double *y, const int *found, const double *g,
                      pneu_event *ev, int n, int *changed) {
  for (int k = 0; k < c->sig.nsrc; ++k) {
    const pneu_signal_src *s = &c->sig.src[k];
    if (!s->ops->fire) continue;
    int any = found == NULL;
    for (int j = 0; found && j < s->nroots; ++j) any |= found[s->root + j] != 0;
    if (any)
      n = s->ops->fire(c, s, t, y, found ? found + s->root : NULL, g + s->root, ev, n, changed);
  }
  return n;
}

unsigned pneu_signals_follow_plc(pneu_circuit *c, int *changed) {
  int cmds[PNEU_PLC_OUT_COUNT];
  for (int k = 0; k < PNEU_PLC_OUT_COUNT; ++k) {
    const int s = k < PNEU_COMP_INPUTS ? c->sig.input[c->sig.plc][k] : -1;
    cmds[k] = s >= 0 ? c->m.sig.value[s] >= 0.5 : -1;
  }
  return pneu_plc_follow(&c->m.plc, cmds, changed);
}

int pneu_signal_input(const pneu_circuit *c, int comp, int k) {
  return comp >= 0 && comp < PNEU_NETLIST_MAX && k >= 0 && k < PNEU_COMP_INPUTS
             ? c->sig.input[comp][k]
             : -1;
}

double pneu_signal_value(const pneu_circuit *c, int i) {
  return i >= 0 && i < c->sig.n ? c->m.sig.value[i] : 0.0;
}

int pneu_signal_locate(const pneu_params *p, int comp, int port, int *line, int *col) {
  if (comp < 0 || comp >= p->netlist.n || port < PNEU_SIGNAL_PORT_AT) return 0;
  const pneu_comp_type *t = pneu_comp_type_find(p->netlist.c[comp].type);
  return t && t->signal && t->signal->locate && t->signal->locate(p, port, line, col);
}

int pneu_signals_root_name(const pneu_circuit *c, int r, char *buf, size_t n) {
  for (int k = 0; k < c->sig.nsrc; ++k) {
    const pneu_signal_src *s = &c->sig.src[k];
    if (r < s->root || r >= s->root + s->nroots) continue;
    if (s->ops->root_name)
      s->ops->root_name(c, s, r - s->root, buf, n);
    else
      snprintf(buf, n, "%s: indicator %d", c->p.netlist.c[s->comp].name, r - s->root);
    return 1;
  }
  return 0;
}
