/*
 * The on/off valves' switching (control.valve, issue 25 item 2): the same actuator model for
 * every valve a PLC command drives, so that the trapezoid's valves are not instant beside the
 * stepper-driven proportional Р2.
 *
 * A command of PLC output k (supply, drain, fast drain, the sensor's feeds, the brake) that
 * changes at t_c reaches its valve at t_c + t_d (control.valve.delay), a timer event located by
 * the solver (indicator t - t_due); from there the opening s_k, a state, moves to the command
 * c_k in {0, 1}:
 *     first order (control.valve.tau T_v > 0)     ds/dt = (c_k - s)/T_v, i.e.
 *                                                 s = c_k + (s_0 - c_k)·exp(-(t - t_c - t_d)/T_v)
 *     a step (T_v = 0)                            s = c_k at the timer event
 *     the stepper (Р2's supply and drain ports with control.valve.r2 = stepper)
 *                                                 ds/dt = dir·r, r = step_rate·step/stroke of the
 *                                                 proportional Р2, dir in {-1, 0, +1} a mode; the
 *                                                 end of the ramp is an event (indicator
 *                                                 dir·(c_k - s)) where s = c_k, dir = 0; no
 *                                                 delay, no lag: the stepper's ramp is its
 *                                                 actuator, as for the proportional Р2 (whose
 *                                                 commands are not delayed either)
 * The opening takes the command's place in every factor of every edge that follows it (the
 * 1 - s of an inverted port included). c_k, dir and the timers change only at events: no if in
 * the derivatives. Before A every opening is 0 (shut), so the start's commands A are delayed as
 * any other. A command that changes again while its delay runs replaces the pending one (its
 * timer restarts): one switch in flight per valve, enough for the cycle's commands (each
 * output switches at most once per cycle).
 *
 * With delay 0, T_v 0 and the solenoid Р2 (the defaults) there is no state, no indicator and no
 * change: the PLC's command is the opening, as before (the golden traces stay bit for bit).
 */
#include <math.h>
#include <stdio.h>

#include "circuit/circuit.h"

static const char *const names[PNEU_PLC_OUT_COUNT] = {"open_supply", "open_drain_fast",
                                                      "open_drain",  "open_feed2",
                                                      "open_sensor", "open_brake"};

const char *pneu_valve_state_name(int k) {
  return k >= 0 && k < PNEU_PLC_OUT_COUNT ? names[k] : NULL;
}

static int is_r2(int k) {
  return k == PNEU_PLC_OUT_SUPPLY || k == PNEU_PLC_OUT_DRAIN || k == PNEU_PLC_OUT_DRAIN_FAST;
}

void pneu_valve_timing_init(pneu_circuit *c) {
  const pneu_params *p = &c->p;
  const pneu_valve_timing_params *vp = &p->control.valve;
  const int program = p->control.level == PNEU_LEVEL_PROGRAM;
  const int stepper = vp->r2 == PNEU_R2_STEPPER && program;
  c->nvalves = 0;
  for (int k = 0; k < PNEU_PLC_OUT_COUNT; ++k) c->valve_state[k] = -1, c->valve_ramp[k] = 0;
  if (!(vp->delay > 0 || vp->tau > 0 || stepper)) return;
  for (int e = 0; e < c->net.nedges; ++e)
    for (int j = 0; j < c->net.edge[e].open.nf; ++j) {
      pneu_factor *f = &c->net.edge[e].open.f[j];
      if (f->kind != PNEU_SIG_PLC) continue;
      const int k = f->arg;
      if (c->valve_state[k] < 0) {
        c->valve_state[k] = pneu_circuit_add_state(c, names[k], "1", 1.0);
        c->valve_ramp[k] = stepper && is_r2(k);
        c->valve_out[c->nvalves++] = k;
      }
      f->ix = c->valve_state[k]; /* the factor reads the opening, not the command */
    }
}

void pneu_valve_timing_rhs(const pneu_circuit *c, const double *y, double *ydot) {
  const double tau = c->p.control.valve.tau, r = pneu_prop_rate(&c->p.control.prop);
  const pneu_valve_mode *m = &c->m.valve;
  for (int i = 0; i < c->nvalves; ++i) {
    const int k = c->valve_out[i], s = c->valve_state[k];
    ydot[s] = c->valve_ramp[k] ? m->dir[k] * r : tau > 0 ? (m->target[k] - y[s]) / tau : 0.0;
  }
}

void pneu_valve_timing_roots(const pneu_circuit *c, double t, const double *y, double *g) {
  const pneu_valve_mode *m = &c->m.valve;
  for (int i = 0; i < c->nvalves; ++i) {
    const int k = c->valve_out[i];
    g[PNEU_VALVE_NROOTS * i] = m->pending[k] ? t - m->due[k] : 1.0;
    g[PNEU_VALVE_NROOTS * i + 1] =
        m->dir[k] ? m->dir[k] * (m->target[k] - y[c->valve_state[k]]) : 1.0;
  }
}

static int event(const pneu_circuit *c, double t, const double *y, pneu_event *ev, int n,
                 int k, const char *what) {
  if (n >= PNEU_MAX_EVENTS_PER_STEP) return n;
  ev[n] = (pneu_event){.t = t, .kind = PNEU_EVENT_SPOOL, .phase = c->m.plc.phase,
                       .x = y[pneu_circuit_cx(c)], .v = y[pneu_circuit_cv(c)]};
  snprintf(ev[n].what, sizeof ev[n].what, "%s: %s", names[k] + 5, what);
  return n + 1;
}

/* The delay of output k is over at t: its opening starts to move to the command. */
static int start(pneu_circuit *c, double t, double *y, int k, pneu_event *ev, int n) {
  pneu_valve_mode *m = &c->m.valve;
  const int s = c->valve_state[k];
  const double to = m->seen[k];
  m->pending[k] = 0;
  m->target[k] = to;
  if (c->valve_ramp[k])
    m->dir[k] = to > y[s] ? 1 : to < y[s] ? -1 : 0;
  else if (!(c->p.control.valve.tau > 0))
    y[s] = to;
  return event(c, t, y, ev, n, k, to > 0 ? "valve opens" : "valve shuts");
}

int pneu_valve_timing_handle(pneu_circuit *c, double t, double *y, const int *found,
                             pneu_event *ev, int n) {
  pneu_valve_mode *m = &c->m.valve;
  for (int i = 0; i < c->nvalves; ++i) {
    const int k = c->valve_out[i];
    if (found[PNEU_VALVE_NROOTS * i] && m->pending[k]) n = start(c, t, y, k, ev, n);
    if (found[PNEU_VALVE_NROOTS * i + 1] && m->dir[k]) { /* end of a ramp: exactly there */
      y[c->valve_state[k]] = m->target[k];
      m->dir[k] = 0;
      n = event(c, t, y, ev, n, k, m->target[k] > 0 ? "fully open" : "shut");
    }
  }
  return n;
}

int pneu_valve_timing_sync(pneu_circuit *c, double t, double *y, pneu_event *ev, int n,
                           int *changed) {
  pneu_valve_mode *m = &c->m.valve;
  const double delay = c->p.control.valve.delay;
  for (int i = 0; i < c->nvalves; ++i) {
    const int k = c->valve_out[i];
    const int cmd = *pneu_plc_output_field(&c->m.plc, (pneu_plc_output)k);
    if (cmd != m->seen[k]) {
      m->seen[k] = cmd;
      m->pending[k] = 1;
      m->due[k] = t + (c->valve_ramp[k] ? 0.0 : delay); /* the stepper: no solenoid's delay */
      *changed = 1;
    }
    if (m->pending[k] && t >= m->due[k]) { /* no delay, or a timer already due */
      n = start(c, t, y, k, ev, n);
      *changed = 1;
    }
    const int s = c->valve_state[k]; /* a ramp already at its end */
    if (m->dir[k] && m->dir[k] * (m->target[k] - y[s]) <= 0) {
      y[s] = m->target[k];
      m->dir[k] = 0;
      *changed = 1;
    }
  }
  return n;
}

void pneu_valve_timing_jacobian(const pneu_circuit *c, double *J, int n) {
  const double tau = c->p.control.valve.tau;
  if (!(tau > 0)) return;
  for (int i = 0; i < c->nvalves; ++i) {
    const int k = c->valve_out[i], s = c->valve_state[k];
    if (!c->valve_ramp[k]) J[s * n + s] = -1.0 / tau;
  }
}
