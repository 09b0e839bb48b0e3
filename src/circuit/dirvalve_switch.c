/*
 * The directional valves' switching (dirvalve.h): the same actuator model as the on/off valves
 * of control.valve (valvetiming.c), per valve instance, with its own parameters.
 *
 * The actuators (ports a, b: solenoids on switching signals, or pilots on chambers) command a
 * position c: a two-position valve with spring return c = 1 while actuated, else 0; with a
 * detent c = 1 once a acts alone, 0 once b acts alone, else it holds; the 5/3 c = +1 while a
 * acts alone, -1 while b acts alone, else 0 (spring-centred; with a detent it holds). A pilot
 * acts while its chamber's gauge pressure exceeds p_pilot: an indicator p - p_a - p_pilot
 * located by the solver. A change of c at t_c reaches the spool at t_c + t_d (the delay, a
 * timer event located by the solver, indicator t - t_due); from there the spool position s,
 * a state, moves to c:
 *     T_v > 0   ds/dt = (c - s)/T_v,   s = c + (s_0 - c)·exp(-(t - t_c - t_d)/T_v)
 *     T_v = 0   s = c at the timer event
 * so a valve switched from rest opens 90 % at t_c + t_d + T_v·ln 10. The 5/3's side (the sign
 * of s its paths read, dirvalve.c) changes at the located root s = 0, armed while the spool
 * moves to the other side (the approach to the centre, s -> 0, crosses nothing). c, the
 * target, the side and the timers change only at events: no if in the derivatives. A change
 * of c while the delay runs replaces the pending one (its timer restarts). Every valve starts
 * at rest (s = 0, its centre for the 5/3), so an actuator on at the start switches it after the
 * delay.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "circuit/circuit.h"
#include "circuit/dirvalve.h"
#include "circuit/sources.h"
#include "circuit/types.h"

static const pneu_dirvalve_params *vparams(const pneu_circuit *c, const pneu_dirvalve *v) {
  return (const pneu_dirvalve_params *)(const void *)((const char *)&c->p + v->off);
}

void pneu_dirvalve_init(pneu_circuit *c) {
  const pneu_netlist_def *d = &c->p.netlist;
  c->ndirvalves = 0;
  for (int i = 0; i < d->n && c->ndirvalves < PNEU_MAX_DIRVALVES; ++i) {
    const pneu_comp_type *t = pneu_comp_type_find(d->c[i].type);
    const int positions = t && t->part ? pneu_dirvalve_positions(t->part) : 0;
    size_t off;
    if (!positions || !pneu_comp_params_offset(t, d, i, &off)) continue;
    const int k = c->ndirvalves++;
    pneu_dirvalve *v = &c->dirvalve[k];
    memset(v, 0, sizeof *v);
    v->name = d->c[i].name;
    v->comp = i;
    v->off = off;
    v->positions = positions;
    const pneu_dirvalve_params *vp = vparams(c, v);
    v->nact = positions == 3 || vp->ret == 1 ? 2 : 1;
    snprintf(v->state, sizeof v->state, "s_%s", v->name);
    v->is = pneu_circuit_add_state(c, v->state, "1", 1.0);
    const char *act[2] = {d->c[i].a, d->c[i].b};
    const pneu_spools sp = {c->spool_def, c->nspools};
    for (int a = 0; a < 2; ++a) {
      v->sol[a] = pneu_open_shut();
      v->pilot_node[a] = -1;
      if (a >= v->nact) continue;
      if (vp->actuation == 1) {
        v->pilot_node[a] = pneu_net_find_node(&c->net, act[a]);
      } else {
        const char *via[2];
        char why[8];
        if (!pneu_open_source(&c->p, &c->L, &sp, d, act[a], 0, &v->sol[a], via, why,
                              sizeof why))
          v->sol[a] = pneu_open_shut(); /* checked by validation */
      }
    }
    for (int e = 0; e < c->net.nedges; ++e) /* its paths read its spool */
      for (int j = 0; j < c->net.edge[e].open.nf; ++j) {
        pneu_factor *f = &c->net.edge[e].open.f[j];
        if (f->kind == PNEU_SIG_VALVE && f->arg == i && f->ix < 0) {
          f->arg = k;
          f->ix = v->is;
        }
      }
  }
}

int pneu_dirvalve_alloc_roots(pneu_circuit *c, int n) {
  for (int k = 0; k < c->ndirvalves; ++k) {
    pneu_dirvalve *v = &c->dirvalve[k];
    const int pilot = vparams(c, v)->actuation == 1;
    v->root[0] = n++; /* the delay's timer */
    v->root[1] = v->positions == 3 ? n++ : -1;
    for (int a = 0; a < 2; ++a) v->root[2 + a] = pilot && a < v->nact ? n++ : -1;
  }
  return n;
}

void pneu_dirvalve_rhs(const pneu_circuit *c, const double *y, double *ydot) {
  for (int k = 0; k < c->ndirvalves; ++k) {
    const pneu_dirvalve *v = &c->dirvalve[k];
    const double tau = vparams(c, v)->tau;
    ydot[v->is] = tau > 0 ? ((double)c->m.dv[k].target - y[v->is]) / tau : 0.0;
  }
}

static double node_pressure(const pneu_circuit *c, const double *y, int j) {
  const pneu_node *nd = &c->net.node[j];
  return nd->kind == PNEU_NODE_CHAMBER ? y[nd->ch.ip] : nd->p;
}

/* Pilot a's indicator: its chamber's gauge pressure over the switching pressure. */
static double pilot_g(const pneu_circuit *c, const pneu_dirvalve *v, const double *y, int a) {
  if (v->pilot_node[a] < 0) return -1.0;
  return node_pressure(c, y, v->pilot_node[a]) - c->p_amb - vparams(c, v)->p_pilot;
}

void pneu_dirvalve_roots(const pneu_circuit *c, double t, const double *y, double *g) {
  for (int k = 0; k < c->ndirvalves; ++k) {
    const pneu_dirvalve *v = &c->dirvalve[k];
    const pneu_dirvalve_mode *m = &c->m.dv[k];
    g[v->root[0]] = m->pending ? t - m->due : 1.0;
    if (v->root[1] >= 0) /* armed while it moves to the other side */
      g[v->root[1]] = m->side && m->target == -m->side ? m->side * y[v->is] : 1.0;
    for (int a = 0; a < 2; ++a)
      if (v->root[2 + a] >= 0) g[v->root[2 + a]] = pilot_g(c, v, y, a);
  }
}

static int event(const pneu_circuit *c, double t, const double *y, pneu_event *ev, int n,
                 const pneu_dirvalve *v, const char *what) {
  if (n >= PNEU_MAX_EVENTS_PER_STEP) return n;
  ev[n] = (pneu_event){.t = t, .kind = PNEU_EVENT_SPOOL, .phase = c->m.plc.phase,
                       .x = y[c->L.x], .v = y[c->L.v]};
  snprintf(ev[n].what, sizeof ev[n].what, "%.24s: %s", v->name, what);
  return n + 1;
}

/* The delay of valve k is over at t: its spool starts to move to the commanded position. */
static int start(pneu_circuit *c, double t, double *y, int k, pneu_event *ev, int n) {
  const pneu_dirvalve *v = &c->dirvalve[k];
  pneu_dirvalve_mode *m = &c->m.dv[k];
  m->pending = 0;
  m->target = m->cmd;
  if (!(vparams(c, v)->tau > 0)) {
    y[v->is] = m->target;
    m->side = m->target;
  } else if (m->side == 0 || (m->target == -m->side && m->side * y[v->is] <= 0)) {
    m->side = m->target; /* from the centre (or at it): the side it moves to */
  }
  static const char *const to2[] = {"to rest", "actuated"};
  static const char *const to3[] = {"to b", "to centre", "to a"};
  return event(c, t, y, ev, n, v, v->positions == 3 ? to3[m->target + 1] : to2[m->target]);
}

int pneu_dirvalve_handle(pneu_circuit *c, double t, double *y, const int *found, pneu_event *ev,
                         int n) {
  for (int k = 0; k < c->ndirvalves; ++k) {
    const pneu_dirvalve *v = &c->dirvalve[k];
    pneu_dirvalve_mode *m = &c->m.dv[k];
    if (found[v->root[0]] && m->pending) n = start(c, t, y, k, ev, n);
    if (v->root[1] >= 0 && found[v->root[1]] && m->side && m->target == -m->side) {
      m->side = -m->side; /* through the centre */
      n = event(c, t, y, ev, n, v, "spool through the centre");
    }
    for (int a = 0; a < 2; ++a)
      if (v->root[2 + a] >= 0 && found[v->root[2 + a]]) {
        m->pilot[a] = found[v->root[2 + a]] > 0;
        n = event(c, t, y, ev, n, v, m->pilot[a] ? (a ? "pilot b on" : "pilot a on")
                                                 : (a ? "pilot b off" : "pilot a off"));
      }
  }
  return n;
}

/* 1 if the switching signal o is on (its factors read the discrete state). */
static int signal_on(const pneu_circuit *c, const pneu_opening_src *o) {
  int on = o->nf > 0;
  for (int j = 0; j < o->nf; ++j) {
    const pneu_factor *f = &o->f[j];
    int s = 0;
    if (f->kind == PNEU_SIG_ONE) s = 1;
    if (f->kind == PNEU_SIG_PLC)
      s = *(const int *)(const void *)((const char *)&c->m.plc + f->plc_off) != 0;
    if (f->kind == PNEU_SIG_SIGNAL) s = pneu_signal_value(c, f->arg) >= 0.5; /* signals.h */
    on = on && (f->invert ? !s : s);
  }
  return on;
}

/* The position valve v's actuators command (last: the one commanded so far). */
static int commanded(const pneu_dirvalve *v, int detent, const int on[2], int last) {
  if (v->positions == 2 && !detent) return on[0] ? 1 : 0;
  const int a = on[0] && !on[1], b = on[1] && !on[0];
  if (v->positions == 2) return a ? 1 : b ? 0 : last;
  return a ? 1 : b ? -1 : detent ? last : 0;
}

int pneu_dirvalve_sync(pneu_circuit *c, double t, double *y, pneu_event *ev, int n,
                       int *changed) {
  for (int k = 0; k < c->ndirvalves; ++k) {
    const pneu_dirvalve *v = &c->dirvalve[k];
    const pneu_dirvalve_params *vp = vparams(c, v);
    pneu_dirvalve_mode *m = &c->m.dv[k];
    if (!m->started) { /* the pilots' states at the start */
      for (int a = 0; a < 2; ++a) m->pilot[a] = v->pilot_node[a] >= 0 && pilot_g(c, v, y, a) > 0;
      m->started = 1;
    }
    int on[2];
    for (int a = 0; a < 2; ++a)
      on[a] = a < v->nact && (vp->actuation == 1 ? m->pilot[a] : signal_on(c, &v->sol[a]));
    const int want = commanded(v, vp->ret == 1, on, m->cmd);
    if (want != m->cmd) {
      m->cmd = want;
      m->pending = 1;
      m->due = t + vp->delay;
      *changed = 1;
    }
    if (m->pending && t >= m->due) { /* no delay, or a timer already due */
      n = start(c, t, y, k, ev, n);
      *changed = 1;
    }
  }
  return n;
}

void pneu_dirvalve_jacobian(const pneu_circuit *c, double *J, int n) {
  for (int k = 0; k < c->ndirvalves; ++k) {
    const pneu_dirvalve *v = &c->dirvalve[k];
    const double tau = vparams(c, v)->tau;
    if (tau > 0) J[v->is * n + v->is] = -1.0 / tau;
  }
}

void pneu_dirvalve_root_names(const pneu_circuit *c, int k, char (*names)[64]) {
  const pneu_dirvalve *v = &c->dirvalve[k];
  static const char *const what[PNEU_DIRVALVE_NROOTS] = {
      "switching delay", "spool through the centre", "pilot a", "pilot b"};
  for (int r = 0; r < PNEU_DIRVALVE_NROOTS; ++r)
    if (v->root[r] >= 0) snprintf(names[v->root[r]], 64, "%.24s: %s", v->name, what[r]);
}
