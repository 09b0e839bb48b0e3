/*
 * Component type "signal_step": a command given by hand at a time -- a push button, a set
 * point switched once. Its one output "out" is `from` until t = `at`, then `to`:
 *     {"name": "S1", "type": "signal_step", "params": {"at": "50 ms", "to": 1}}
 * and "S1.out" is a signal any restriction ("open": "S1.out") or part input ("in") follows.
 * The switch is event-located: its indicator t - at is root-found by the solver (signals.h), so
 * the value changes at t = at within the root finder's tolerance, never inside a step.
 */
#include <stdio.h>

#include "circuit/circuit.h"
#include "circuit/frag.h"
#include "circuit/signals.h"
#include "circuit/types.h"

/* An instance's parameters (its own: pneu_component_def.own_params). */
typedef struct pneu_sigstep {
  double at;   /* [s] the instant of the step */
  double from; /* [-] the value before */
  double to;   /* [-] the value after */
} pneu_sigstep;
_Static_assert(sizeof(pneu_sigstep) <= sizeof(pneu_own_params), "a signal step's parameters fit");

static const pneu_sigstep *params_of(const pneu_netlist_def *d, int i) {
  return (const pneu_sigstep *)(const void *)&d->c[i].own_params;
}

static int outputs(const pneu_params *p, const pneu_netlist_def *d, int i, pneu_signal_out *out,
                   int max) {
  (void)p;
  if (max < 1) return 0;
  out[0] = (pneu_signal_out){"out", params_of(d, i)->from};
  return 1;
}

static void roots(const pneu_circuit *c, const pneu_signal_src *s, double t, const double *y,
                  double *g) {
  (void)y;
  g[0] = c->m.sig.state[s->slot] ? 1.0 : t - params_of(&c->p.netlist, s->comp)->at;
}

static int fire(pneu_circuit *c, const pneu_signal_src *s, double t, double *y, const int *found,
                const double *g, pneu_event *ev, int n, int *changed) {
  if (c->m.sig.state[s->slot] || (found ? found[0] <= 0 : g[0] < 0)) return n;
  const pneu_sigstep *st = params_of(&c->p.netlist, s->comp);
  c->m.sig.state[s->slot] = 1;
  c->m.sig.value[s->first] = st->to;
  *changed = 1;
  char what[64];
  snprintf(what, sizeof what, "%.40s = %g", c->sig.name[s->first], st->to);
  return pneu_circuit_push_event(ev, n, t, y, c, PNEU_EVENT_SIGNAL, what);
}

static void root_name(const pneu_circuit *c, const pneu_signal_src *s, int k, char *buf,
                      size_t n) {
  (void)k;
  snprintf(buf, n, "%s: t >= at", c->p.netlist.c[s->comp].name);
}

const pneu_signal_ops pneu_sigstep_ops = {.outputs = outputs,
                                          .nroots = pneu_signal_one_root,
                                          .roots = roots,
                                          .fire = fire,
                                          .root_name = root_name};

const pneu_param_info pneu_sigstep_frag[] = {
    PNEU_ROW_REAL("at", offsetof(pneu_sigstep, at), 0, 0, 1e6, 0, "s", "t_s", "", "assumed",
                  "instant the signal steps from `from` to `to`"),
    PNEU_ROW_REAL("from", offsetof(pneu_sigstep, from), 0, -1e9, 1e9, 0, "1", "", "", "assumed",
                  "value of the signal before the step"),
    PNEU_ROW_REAL("to", offsetof(pneu_sigstep, to), 1, -1e9, 1e9, 0, "1", "", "", "assumed",
                  "value of the signal after the step"),
};
const size_t pneu_sigstep_nfrag = sizeof pneu_sigstep_frag / sizeof pneu_sigstep_frag[0];
