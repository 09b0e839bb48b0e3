/*
 * Component "proportional Р2": the main distributor of Fig. 2 as a 5/3 proportional spool moved
 * by a stepper motor (the listing's `ds` input), and the command strategies that drive it
 * (control.strategy afe, profile; see docs/model.md, section "Proportional Р2").
 *
 * Spool position u in [-1, 1] (a state, y[L.u]). Port openings, with the overlap δ
 * (control.prop.deadband):
 *     a(s) = clamp((s - δ)/(1 - δ), 0, 1)
 *     P -> A (supply to chamber 1) and B -> T (chamber 2 to exhaust): a(u)
 *     P -> B (supply to chamber 2) and A -> T (chamber 1 to exhaust): a(-u)   (counter-pressure)
 * each port a restriction of the table (valve.prop_supply, valve.prop_exhaust: diameter + ξ, or
 * ISO 6358 C, b or the datasheet nominal flow q_n) at opening a.
 *
 * The stepper: a commanded position is rounded to whole steps (N = stroke/step steps from
 * centre to full opening), and the spool moves towards it at the rate limit
 *     du/dt = dir · r,   r = step_rate · step / stroke,   dir in {-1, 0, +1} a discrete mode,
 * so a command cannot jump: a ramp of |Δu| takes |Δu|/r. The end of a ramp is an event located
 * by the solver (indicator dir·(u_target - u)), where u is set to the target and dir to 0; the
 * kinks of a(u) at u = ±δ are located too. No if in the derivatives: dir changes only at events.
 * The steps are not resolved in time (the ramp is the stepper's mean motion).
 *
 * Strategies (one indicator, the next switch of the command):
 *   afe      u = +1 from A; at F (x = x_switch, or t = t_switch) u = -1; when v falls to 0
 *            (located) u = 0 and the brake is commanded (D), or at t = t_brake if earlier.
 *   profile  u = u_k from t_k on (the table control.profile); after the last point, when v falls
 *            to 0 (or the carriage sticks after having moved), u = 0 and the brake.
 *   rate     the spool rate du/dt = s_k·r from t_k on (s_k in [-1, 1] from control.profile: the
 *            stepper's mean motion at a fraction of its maximum pulse rate), until the spool
 *            reaches its stop ±1 (the ramp's end event); the brake as for profile (the direct
 *            method of src/fit/ocp_direct.c: the true control, continuous in s_k, where the
 *            command of profile is rounded to whole steps).
 *   servo    sampled closed-loop control (src/control/servo.c): at t_k = k·period (a time
 *            event) the position and speed are measured with the noise of control.fb.*, the law
 *            gives u_k, and u_(k-d) is commanded (d = delay/period rounded: the sensor and
 *            controller delay); the brake D with u = 0 at the first applied sample that found
 *            the carriage in the band and slow.
 */
#include <math.h>
#include <stdio.h>

#include "circuit/circuit.h"
#include "control/servo.h"
#include "circuit/parts.h"
#include "circuit/sources.h"
#include "circuit/types.h"

/* The part (type "prop_valve", parts.h): its ports P -> A and B -> T open for
 * u > 0, P -> B and A -> T for u < 0; a netlist of strategy afe, profile, rate or servo that
 * declares none gets the article's, under the name data/netlist/proportional.json gives it
 * (sources.c). The program level's part (its spool is commanded directly, not by the
 * circuit's spools). */
#define PROP_(neg) {PNEU_PF_PROP, 0, neg, PNEU_VIA_SELF}
static const pneu_part_port ports[] = {
    {"PA", {PROP_(0)}, {PROP_(0)}, 0, "proportional Р2 port P -> A: supply -> chamber 1"},
    {"BT", {PROP_(0)}, {PROP_(0)}, 0, "proportional Р2 port B -> T: chamber 2 -> exhaust"},
    {"PB", {PROP_(1)}, {PROP_(1)}, 0, "proportional Р2 port P -> B: supply -> chamber 2"},
    {"AT", {PROP_(1)}, {PROP_(1)}, 0, "proportional Р2 port A -> T: chamber 1 -> exhaust"},
};
#undef PROP_
static const size_t nports = sizeof ports / sizeof ports[0];

const pneu_part_desc pneu_proportional_distributor_part = {
    PNEU_PART_DISTRIBUTOR, "Р2 proportional 5/3 distributor, stepper-driven",
    PNEU_PART_PROGRAM, 1, "proportional distributor (prop_valve)",
    "needs control.strategy afe, profile, rate or servo (abcde drives the on/off main_valve)",
    NULL, ports, &nports};

pneu_factor pneu_factor_prop(int iu, int neg, double deadband) {
  return (pneu_factor){.kind = PNEU_SIG_PROP, .arg = iu, .invert = neg, .scale = deadband,
                       .ix = -1};
}

double pneu_prop_opening(double s, double deadband, double *da) {
  *da = 0.0;
  if (s <= deadband) return 0.0;
  if (s >= 1.0) return 1.0;
  *da = 1.0 / (1.0 - deadband);
  return (s - deadband) * *da;
}

double pneu_prop_rate(const pneu_prop_params *pp) {
  return pp->step_rate * pp->step / pp->stroke;
}

double pneu_prop_quantize(const pneu_prop_params *pp, double u) {
  const double n = floor(pp->stroke / pp->step + 0.5); /* steps from centre to full opening */
  const double q = floor(u * n + 0.5) / n;
  return q > 1.0 ? 1.0 : q < -1.0 ? -1.0 : q;
}

/* Command the spool to u (rounded to steps): start a ramp, or none if it is there. */
static void command(pneu_circuit *c, const double *y, double u) {
  const double q = pneu_prop_quantize(&c->p.control.prop, u);
  const double now = y[c->L.u];
  c->m.prop.target = q;
  c->m.prop.dir = q > now ? 1 : q < now ? -1 : 0;
  c->m.prop.speed = 1.0;
}

/* Strategy rate: move the spool at s·r towards its stop (none if it is there or s = 0). */
static void command_rate(pneu_circuit *c, const double *y, double s) {
  pneu_prop_mode *m = &c->m.prop;
  const double now = y[c->L.u];
  m->target = s > 0 ? 1.0 : -1.0;
  m->dir = s > 0 && now < 1.0 ? 1 : s < 0 && now > -1.0 ? -1 : 0;
  m->speed = fabs(s);
}

void pneu_prop_rhs(const pneu_circuit *c, double *ydot) {
  if (c->L.u < 0) return;
  ydot[c->L.u] = c->m.prop.dir * c->m.prop.speed * pneu_prop_rate(&c->p.control.prop);
}

/* The strategy's next switch: afe phase 0 the switch F, phase 1 and a finished profile v = 0,
 * a profile its next point; +1 when none is pending. */
void pneu_prop_roots(const pneu_circuit *c, double t, const double *y, double *g) {
  const pneu_control_params *cp = &c->p.control;
  const double u = y[c->L.u], dband = cp->prop.deadband;
  const pneu_prop_mode *m = &c->m.prop;
  g[0] = m->dir ? m->dir * (m->target - u) : 1.0;
  g[1] = dband > 0 ? u - dband : 1.0;
  g[2] = dband > 0 ? u + dband : 1.0;
  g[3] = 1.0;
  if (m->braked) return;
  /* the brake D: when v falls to 0, or at t_brake if that comes first (the indicator's first
   * zero; continuous, with a kink where the two meet) */
  const double v = y[pneu_circuit_cv(c)]; /* the controlled body's */
  const double brake = cp->t_brake > 0 ? fmin(v, cp->t_brake - t) : v;
  if (cp->strategy == PNEU_STRATEGY_SERVO) {
    g[3] = t - m->t_next;
    return;
  }
  if (cp->strategy == PNEU_STRATEGY_AFE) {
    if (m->phase == 0)
      g[3] = cp->switch_kind == PNEU_SWITCH_TIME ? t - cp->t_switch
                                                 : y[pneu_circuit_cx(c)] - cp->x_switch;
    else
      g[3] = brake;
  } else if (m->phase < cp->profile.n) {
    g[3] = t - cp->profile.x[m->phase];
  } else {
    g[3] = brake;
  }
}

static int event(pneu_circuit *c, double t, const double *y, pneu_event *ev, int n, int phase,
                 const char *what) {
  if (n >= PNEU_MAX_EVENTS_PER_STEP) return n;
  ev[n] = (pneu_event){.t = t, .kind = PNEU_EVENT_COMMAND, .phase = phase,
                       .x = y[pneu_circuit_cx(c)],
                       .v = y[pneu_circuit_cv(c)]};
  snprintf(ev[n].what, sizeof ev[n].what, "%s", what);
  return n + 1;
}

/* The name of the netlist's proportional valve for the events: the part that sets the openings
 * of the spool position (its ports' via, sources.c), else the netlist's part of its type. */
static const char *valve_name(const pneu_circuit *c) {
  for (int k = 0; k < c->net.nedges; ++k)
    if (c->net.edge[k].open.nf > 0 && c->net.edge[k].open.f[0].kind == PNEU_SIG_PROP &&
        c->net.edge[k].via[0])
      return c->net.edge[k].via[0];
  pneu_part_ref parts[PNEU_NETLIST_MAX]; /* no restriction on its ports: the part itself */
  const int n = pneu_parts_list(&c->p, &c->p.netlist, parts, PNEU_NETLIST_MAX);
  for (int i = 0; i < n; ++i)
    if (parts[i].type->part == &pneu_proportional_distributor_part) return parts[i].name;
  return "the proportional valve";
}

/* The brake D with the spool to its centre: the strategy is done. */
static int brake_now(pneu_circuit *c, const double *y, pneu_event *ev, int n, double t,
                     const char *what) {
  c->m.prop.braked = 1;
  command(c, y, 0.0);
  c->m.plc.brake = 1;
  c->m.plc.cmd_d = 1;
  c->m.plc.phase = PNEU_PHASE_BRAKE;
  return event(c, t, y, ev, n, PNEU_PHASE_BRAKE, what);
}

/* A servo sample at t: measure, queue the law's command, apply the one due (no event record:
 * a sample that changes the command only restarts the ramp). */
static int servo_sample(pneu_circuit *c, double t, const double *y, pneu_event *ev, int n) {
  const pneu_control_params *cp = &c->p.control;
  pneu_prop_mode *m = &c->m.prop;
  double xm, vm;
  pneu_plc_measure(&cp->fb, t, y[pneu_circuit_cx(c)], y[pneu_circuit_cv(c)], &xm, &vm);
  const pneu_cbody *b = &c->body[c->ctl]; /* the controlled body's pressure force less F_ext */
  const double Fp = pneu_cbody_pressure_force(b, y) - pneu_circuit_body(c)->F_ext;
  int brake;
  const double u = pneu_servo_law(&cp->servo, cp->x_target - xm, vm, Fp, &brake);
  const int d = (int)floor(cp->fb.delay / cp->servo.period + 0.5), k = m->samples++;
  m->q_u[(k + d) % PNEU_SERVO_QUEUE] = u;
  m->q_brake[(k + d) % PNEU_SERVO_QUEUE] = brake;
  m->t_next = (k + 1) * cp->servo.period;
  if (k < d) return n; /* nothing due yet: the spool stays centred */
  const int slot = k % PNEU_SERVO_QUEUE;
  if (m->q_brake[slot]) {
    char what[64];
    snprintf(what, sizeof what, "D: servo in the band, %s to u = 0, brake commanded",
             valve_name(c));
    return brake_now(c, y, ev, n, t, what);
  }
  const double q = pneu_prop_quantize(&cp->prop, m->q_u[slot]);
  if (q != m->target || !m->dir) command(c, y, q);
  return n;
}

/* Advance the strategy once its indicator crossed (or stands beyond) zero. */
static int advance(pneu_circuit *c, double t, const double *y, pneu_event *ev, int n) {
  const pneu_control_params *cp = &c->p.control;
  pneu_prop_mode *m = &c->m.prop;
  char what[64];
  if (cp->strategy == PNEU_STRATEGY_SERVO) return servo_sample(c, t, y, ev, n);
  if (cp->strategy == PNEU_STRATEGY_AFE && m->phase == 0) {
    m->phase = 1;
    command(c, y, -1.0);
    c->m.plc.phase = PNEU_PHASE_SLOW;
    snprintf(what, sizeof what, "F: switch, %s to u = -1", valve_name(c));
    return event(c, t, y, ev, n, PNEU_PHASE_SLOW, what);
  }
  if (cp->strategy == PNEU_STRATEGY_PROFILE && m->phase < cp->profile.n) {
    const double u = cp->profile.y[m->phase++];
    command(c, y, u);
    snprintf(what, sizeof what, "profile: %s to u = %g", valve_name(c), c->m.prop.target);
    return event(c, t, y, ev, n, c->m.plc.phase, what);
  }
  if (cp->strategy == PNEU_STRATEGY_RATE && m->phase < cp->profile.n) {
    const double r = cp->profile.y[m->phase++];
    command_rate(c, y, r);
    snprintf(what, sizeof what, "rate: %s spool at %g of its maximum rate", valve_name(c), r);
    return event(c, t, y, ev, n, c->m.plc.phase, what);
  }
  snprintf(what, sizeof what, "D: %s, %s to u = 0, brake commanded",
           cp->t_brake > 0 && t >= cp->t_brake && y[pneu_circuit_cv(c)] > 0 ? "t = t_brake"
                                                                            : "v = 0",
           valve_name(c));
  return brake_now(c, y, ev, n, t, what);
}

/* A located crossing of the prop indicators at t. */
int pneu_prop_handle(pneu_circuit *c, double t, double *y, const int *found, pneu_event *ev,
                     int n) {
  pneu_prop_mode *m = &c->m.prop;
  if (found[0] && m->dir) { /* end of a ramp: exactly at the target */
    y[c->L.u] = m->target;
    m->dir = 0;
    if (n < PNEU_MAX_EVENTS_PER_STEP) {
      ev[n] = (pneu_event){.t = t, .kind = PNEU_EVENT_SPOOL, .phase = c->m.plc.phase,
                           .x = y[pneu_circuit_cx(c)], .v = y[pneu_circuit_cv(c)]};
      snprintf(ev[n].what, sizeof ev[n].what, "%s: spool at u = %g", valve_name(c), m->target);
      ++n;
    }
  }
  if (found[3] && !m->braked) n = advance(c, t, y, ev, n);
  return n;
}

/* Commands already due at (t, y) (start, a switch at t = 0, a carriage that stuck). */
int pneu_prop_settle(pneu_circuit *c, double t, double *y, pneu_event *ev, int n, int *changed) {
  pneu_prop_mode *m = &c->m.prop;
  const int held = pneu_body_is_held(c->m.body[c->ctl]);
  if (!held) m->moved = 1;
  if (m->dir && m->dir * (m->target - y[c->L.u]) <= 0) {
    y[c->L.u] = m->target;
    m->dir = 0;
    *changed = 1;
  }
  for (int guard = 0; guard < PNEU_TABLE_MAX + 2 && !m->braked; ++guard) {
    double g[4];
    pneu_prop_roots(c, t, y, g);
    const int speed_root = c->p.control.strategy != PNEU_STRATEGY_SERVO &&
                           !(c->p.control.strategy == PNEU_STRATEGY_AFE && m->phase == 0) &&
                           !((c->p.control.strategy == PNEU_STRATEGY_PROFILE ||
                              c->p.control.strategy == PNEU_STRATEGY_RATE) &&
                             m->phase < c->p.control.profile.n);
    const int due = speed_root ? (m->moved && (held || g[3] < 0)) : g[3] >= 0;
    if (!due) break;
    n = advance(c, t, y, ev, n);
    *changed = 1;
  }
  return n;
}

void pneu_prop_start(pneu_circuit *c, double *y) {
  c->m.prop = (pneu_prop_mode){.speed = 1.0};
  y[c->L.u] = 0.0;
  if (c->p.control.strategy == PNEU_STRATEGY_AFE) command(c, y, 1.0);
}
