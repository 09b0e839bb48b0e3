/*
 * Component type "sequence": a step controller as data (GRAFCET / IEC 60848 in spirit, as
 * FluidSIM offers; docs/parts.md §3). Its program (steps, actions, transitions) is written in
 * the component's entry of the netlist and read into pneu_params.sequence
 * (src/io/config_sequence.c); its logic is src/control/sequence.c. Here it is a signal source
 * (signals.h): its outputs are the program's outputs ("SEQ.Y1"), which valves' solenoids (a
 * part's "in") and restrictions ("open") follow; each transition is one event indicator,
 *     g = REF - value (REF >= value), value - REF (REF <= value), t - t_enter - T (after T),
 * while its step is active, -1 otherwise, root-found by the solver: a transition fires at the
 * located crossing (or at once, when the step is entered with its condition already holding),
 * never by an `if` in the derivatives. REF is a signal of the netlist, a body's position
 * BODY.x [m] or a chamber's pressure CHAMBER.p [Pa, absolute].
 */
#include <stdio.h>
#include <string.h>

#include "circuit/circuit.h"
#include "circuit/signals.h"
#include "circuit/types.h"
#include "control/sequence.h"

/* What a transition's indicator reads (pneu_signal_src.argk). */
enum { REF_SIGNAL = 0, REF_STATE = 1, REF_TIMER = 2, REF_NONE = 3 };
/* A check's port of a step, of a transition (located by locate()). */
enum { STEP_AT = PNEU_SIGNAL_PORT_AT, TRANS_AT = PNEU_SIGNAL_PORT_AT + PNEU_SEQ_STEPS };

/* 1 if component i of d is the program's component. */
static int is_program(const pneu_params *p, const pneu_netlist_def *d, int i) {
  return p->sequence.nsteps > 0 && strcmp(p->sequence.comp, d->c[i].name) == 0;
}

static int outputs(const pneu_params *p, const pneu_netlist_def *d, int i, pneu_signal_out *out,
                   int max) {
  if (!is_program(p, d, i)) return 0;
  const pneu_sequence_def *q = &p->sequence;
  double stored[PNEU_SEQ_OUTPUTS], v[PNEU_SEQ_OUTPUTS];
  memcpy(stored, q->init, sizeof stored);
  pneu_seq_enter(q, 0, stored);
  pneu_seq_outputs(q, 0, stored, v);
  int n = 0;
  for (int j = 0; j < q->noutputs && n < max; ++j) {
    snprintf(out[n].name, sizeof out[n].name, "%s", q->output[j]);
    out[n++].init = v[j];
  }
  return n;
}

static int nroots(const pneu_params *p, const pneu_netlist_def *d, int i) {
  return is_program(p, d, i) ? p->sequence.ntrans : 0;
}

/* The kind and index of what ref reads in d ("BODY.x", "CHAMBER.p" or a signal of s); the
 * circuit c, if given, gives the state index; -1 if nothing. */
static int resolve(const pneu_params *p, const pneu_netlist_def *d, const pneu_signals *s,
                   const pneu_circuit *c, const char *ref, int *kind) {
  const char *dot = strrchr(ref, '.');
  *kind = REF_NONE;
  if (dot && (strcmp(dot, ".x") == 0 || strcmp(dot, ".p") == 0)) {
    char name[PNEU_SIGNAL_NAME];
    snprintf(name, sizeof name, "%.*s", (int)(dot - ref), ref);
    const int pos = dot[1] == 'x';
    int body = 0, found = -1, any_body = 0;
    for (int j = 0; j < d->n; ++j) {
      const int kind_j = pneu_comp_kind_of(d->c[j].type);
      if (kind_j == PNEU_COMP_BODY) any_body = 1;
      if (strcmp(d->c[j].name, name) == 0) {
        if (pos && kind_j == PNEU_COMP_BODY) found = body;
        if (!pos && kind_j == PNEU_COMP_CHAMBER) found = 0;
        break;
      }
      if (kind_j == PNEU_COMP_BODY) ++body;
    }
    if (pos && found < 0 && !any_body && strcmp(name, "carriage") == 0) found = 0; /* implicit */
    (void)p;
    if (found >= 0) {
      *kind = REF_STATE;
      if (!c) return 0;
      return pos ? c->L.bx[found] : pneu_circuit_pressure_state(c, name);
    }
  }
  const int k = pneu_signal_find(s, ref);
  if (k >= 0) *kind = REF_SIGNAL;
  return k;
}

static void build(const pneu_circuit *c, pneu_signal_src *s) {
  const pneu_sequence_def *q = &c->p.sequence;
  for (int k = 0; k < s->nroots; ++k) {
    const pneu_seq_transition *tr = &q->trans[k];
    if (tr->kind == PNEU_SEQ_AFTER) {
      s->argk[k] = REF_TIMER;
      s->arg[k] = -1;
      continue;
    }
    s->arg[k] = resolve(&c->p, &c->p.netlist, &c->sig, c, tr->ref, &s->argk[k]);
  }
}

/* The indicator of transition k at (t, y) with step `active`. */
static double indicator(const pneu_circuit *c, const pneu_signal_src *s, int k, int active,
                        double t, const double *y) {
  const pneu_seq_transition *tr = &c->p.sequence.trans[k];
  if (tr->from != active) return -1.0;
  const int a = s->arg[k];
  const double ref = s->argk[k] == REF_SIGNAL  ? c->m.sig.value[a]
                     : s->argk[k] == REF_STATE ? y[a]
                                               : 0.0;
  return pneu_seq_indicator(tr, ref, t, c->m.sig.t_enter[s->slot]);
}

static void roots(const pneu_circuit *c, const pneu_signal_src *s, double t, const double *y,
                  double *g) {
  const int active = c->m.sig.state[s->slot];
  for (int k = 0; k < s->nroots; ++k) g[k] = indicator(c, s, k, active, t, y);
}

/* Enter step `to` of the program by transition k at t: its outputs, an event. */
static int enter(pneu_circuit *c, const pneu_signal_src *s, int k, double t, const double *y,
                 pneu_event *ev, int n) {
  const pneu_sequence_def *q = &c->p.sequence;
  const pneu_seq_transition *tr = &q->trans[k];
  c->m.sig.state[s->slot] = tr->to;
  c->m.sig.t_enter[s->slot] = t;
  double *stored = &c->m.sig.stored[s->first];
  pneu_seq_enter(q, tr->to, stored);
  pneu_seq_outputs(q, tr->to, stored, &c->m.sig.value[s->first]);
  char what[64];
  snprintf(what, sizeof what, "%.10s: %.10s -> %.10s (%.24s)", c->p.netlist.c[s->comp].name,
           q->step[tr->from], q->step[tr->to], tr->text);
  return pneu_circuit_push_event(ev, n, t, y, c, PNEU_EVENT_SIGNAL, what);
}

static int fire(pneu_circuit *c, const pneu_signal_src *s, double t, double *y, const int *found,
                const double *g, pneu_event *ev, int n, int *changed) {
  (void)g; /* recomputed: a transition changes the step, and the next step's conditions */
  for (int pass = 0; pass < PNEU_SEQ_STEPS; ++pass) {
    const int active = c->m.sig.state[s->slot];
    int k = 0;
    for (; k < s->nroots; ++k) {
      if (c->p.sequence.trans[k].from != active) continue;
      if ((pass == 0 && found && found[k] > 0) || indicator(c, s, k, active, t, y) >= 0) break;
    }
    if (k == s->nroots) break;
    n = enter(c, s, k, t, y, ev, n);
    *changed = 1;
  }
  return n;
}

static void start(pneu_circuit *c, const pneu_signal_src *s, double t) {
  (void)t;
  double *stored = &c->m.sig.stored[s->first];
  memcpy(stored, c->p.sequence.init, sizeof(double) * (size_t)s->n);
  pneu_seq_enter(&c->p.sequence, 0, stored);
}

static void root_name(const pneu_circuit *c, const pneu_signal_src *s, int k, char *buf,
                      size_t n) {
  const pneu_seq_transition *tr = &c->p.sequence.trans[k];
  snprintf(buf, n, "%.16s: %.12s -> %.12s (%.14s)", c->p.netlist.c[s->comp].name,
           c->p.sequence.step[tr->from], c->p.sequence.step[tr->to], tr->text);
}

static int check(const pneu_params *p, const pneu_netlist_def *d, int i, const pneu_signals *s,
                 char *why, size_t n, int *port) {
  const pneu_component_def *c = &d->c[i];
  const char *given[] = {c->a, c->b, c->open, c->volume};
  const char *member[] = {"a", "b", "open", "volume"};
  for (int k = 0; k < 4; ++k)
    if (given[k][0]) {
      *port = k < 2 ? k : 2;
      snprintf(why, n, "netlist.%s.%s: a sequence takes no %s (its program is its \"steps\" "
               "and \"transitions\"; its outputs are signals \"%s.OUTPUT\")", c->name,
               member[k], member[k], c->name);
      return 0;
    }
  for (int j = 0; j < i; ++j) {
    const pneu_comp_type *tj = pneu_comp_type_find(d->c[j].type);
    if (tj && tj->signal == &pneu_sequence_ops) {
      *port = -1;
      snprintf(why, n, "netlist.%s: a second sequence (\"%s\" is one); a drive has one step "
               "program", c->name, d->c[j].name);
      return 0;
    }
  }
  if (!is_program(p, d, i)) {
    *port = -1;
    snprintf(why, n, "netlist.%s: a sequence without a program (give it \"steps\": [{\"name\": "
             "...}, ...] and \"transitions\": [{\"from\": ..., \"to\": ..., \"if\": ...}, ...])",
             c->name);
    return 0;
  }
  const pneu_sequence_def *q = &p->sequence;
  int step, trans;
  char w[512];
  if (!pneu_seq_check(q, w, sizeof w, &step, &trans)) {
    *port = step >= 0 ? STEP_AT + step : trans >= 0 ? TRANS_AT + trans : -1;
    snprintf(why, n, "netlist.%s.steps: %s", c->name, w);
    return 0;
  }
  for (int k = 0; k < q->ntrans; ++k) {
    const pneu_seq_transition *tr = &q->trans[k];
    if (tr->kind == PNEU_SEQ_AFTER) continue;
    int kind;
    (void)resolve(p, d, s, NULL, tr->ref, &kind);
    if (kind != REF_NONE) continue;
    char list[768];
    *port = TRANS_AT + k;
    snprintf(why, n, "netlist.%s.transitions[%d].if: \"%s\" is no signal (known: %s), no "
             "body's position BODY.x and no chamber's pressure CHAMBER.p", c->name, k, tr->ref,
             pneu_signal_names(s, list, sizeof list));
    return 0;
  }
  return 1;
}

static int locate(const pneu_params *p, int port, int *line, int *col) {
  const pneu_sequence_def *q = &p->sequence;
  const int step = port - STEP_AT, trans = port - TRANS_AT;
  if (trans >= 0 && trans < q->ntrans) {
    *line = q->trans[trans].line;
    *col = q->trans[trans].col;
  } else if (step >= 0 && step < q->nsteps && port < TRANS_AT) {
    *line = q->step_line[step];
    *col = q->step_col[step];
  } else {
    return 0;
  }
  return *line > 0;
}

const pneu_signal_ops pneu_sequence_ops = {.outputs = outputs,
                                           .check = check,
                                           .nroots = nroots,
                                           .roots = roots,
                                           .fire = fire,
                                           .root_name = root_name,
                                           .start = start,
                                           .build = build,
                                           .locate = locate,
                                           .program = 1};
