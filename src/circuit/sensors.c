/*
 * Switching sensors as signal sources (signals.h; docs/parts.md §4): each has one output "out"
 * (0 or 1), a transition of a step program or a valve's solenoid reads it ("PS1.out"), and its
 * column sig_NAME_out in the trace.
 *
 *   pressure_switch  the chamber on its port a: on when p >= p_on, off again when p <= p_off
 *                    (p_off <= p_on: the hysteresis p_on - p_off; absolute pressures, or
 *                    marked gauge: "4 bar gauge")
 *   limit_switch     the body on its port a (a body of the netlist, or "carriage" for the
 *                    drive's own): a limit switch or proximity sensor at position x_s; on
 *                    when the body is at or beyond it (side above: x >= x_s; below: x <= x_s),
 *                    off again when it is back by the hysteresis (x <= x_s - hyst; x >= x_s +
 *                    hyst)
 *
 * Each switches at a located event: one indicator, g = q - q_on while off and q_off - q while
 * on (q the pressure, or the position signed by the side), root-found by the solver; the
 * switch fires where g rises through 0 (at the start, and after other events, where g > 0).
 * Nothing in the derivatives depends on the mode but through the signal's followers.
 */
#include <stdio.h>
#include <string.h>

#include "circuit/circuit.h"
#include "circuit/frag.h"
#include "circuit/signals.h"
#include "circuit/types.h"

/* An instance's parameters (its own: pneu_component_def.own_params). */
typedef struct pneu_pswitch {
  double p_on;  /* [Pa] switches on at p >= p_on */
  double p_off; /* [Pa] switches off at p <= p_off */
} pneu_pswitch;
typedef struct pneu_lswitch {
  double x;    /* [m] switching position x_s */
  double hyst; /* [m] hysteresis */
  int side;    /* 0 above (on for x >= x_s), 1 below (on for x <= x_s) */
} pneu_lswitch;
_Static_assert(sizeof(pneu_pswitch) <= sizeof(pneu_own_params), "a switch's parameters fit");
_Static_assert(sizeof(pneu_lswitch) <= sizeof(pneu_own_params), "a switch's parameters fit");

static const void *own(const pneu_netlist_def *d, int i) { return &d->c[i].own_params; }

/* The switch's measured quantity and thresholds: q, q_on, q_off (q rises towards on). */
static void measure(const pneu_circuit *c, const pneu_signal_src *s, const double *y, double *q,
                    double *on, double *off) {
  const pneu_netlist_def *d = &c->p.netlist;
  const double v = y[s->arg[0]];
  if (s->argk[0] == 0) { /* pressure */
    const pneu_pswitch *ps = own(d, s->comp);
    *q = v, *on = ps->p_on, *off = ps->p_off;
  } else {
    const pneu_lswitch *ls = own(d, s->comp);
    const double sign = ls->side ? -1.0 : 1.0; /* below: on for x <= x_s */
    *q = sign * v, *on = sign * ls->x, *off = sign * ls->x - ls->hyst;
  }
}

static int outputs(const pneu_params *p, const pneu_netlist_def *d, int i, pneu_signal_out *out,
                   int max) {
  (void)p, (void)d, (void)i;
  if (max < 1) return 0;
  out[0] = (pneu_signal_out){"out", 0.0}; /* settled at the start */
  return 1;
}

static void roots(const pneu_circuit *c, const pneu_signal_src *s, double t, const double *y,
                  double *g) {
  (void)t;
  double q, on, off;
  measure(c, s, y, &q, &on, &off);
  g[0] = c->m.sig.value[s->first] > 0.5 ? off - q : q - on;
}

static int fire(pneu_circuit *c, const pneu_signal_src *s, double t, double *y, const int *found,
                const double *g, pneu_event *ev, int n, int *changed) {
  (void)g;
  double q, on, off;
  measure(c, s, y, &q, &on, &off);
  const int was = c->m.sig.value[s->first] > 0.5;
  const double gi = was ? off - q : q - on;
  if (!(found ? found[0] > 0 : gi > 0.0)) return n;
  c->m.sig.value[s->first] = was ? 0.0 : 1.0;
  *changed = 1;
  char what[64];
  snprintf(what, sizeof what, "%.40s = %d", c->sig.name[s->first], !was);
  return pneu_circuit_push_event(ev, n, t, y, c, PNEU_EVENT_SIGNAL, what);
}

static void root_name(const pneu_circuit *c, const pneu_signal_src *s, int k, char *buf,
                      size_t n) {
  (void)k;
  snprintf(buf, n, "%s: switching threshold", c->p.netlist.c[s->comp].name);
}

/* The state the switch on component i reads: the pressure of its chamber, the position of its
 * body (the drive's carriage by "carriage" when the netlist declares no body). */
static int body_index(const pneu_netlist_def *d, const char *name) {
  int k = 0, any = 0;
  for (int j = 0; j < d->n; ++j)
    if (pneu_comp_kind_of(d->c[j].type) == PNEU_COMP_BODY) {
      any = 1;
      if (strcmp(d->c[j].name, name) == 0) return k;
      ++k;
    }
  return !any && strcmp(name, "carriage") == 0 ? 0 : -1;
}

static void build_pressure(const pneu_circuit *c, pneu_signal_src *s) {
  s->argk[0] = 0;
  s->arg[0] = pneu_circuit_pressure_state(c, c->p.netlist.c[s->comp].a);
}

static void build_position(const pneu_circuit *c, pneu_signal_src *s) {
  s->argk[0] = 1;
  s->arg[0] = c->L.bx[body_index(&c->p.netlist, c->p.netlist.c[s->comp].a)];
}

/* Only port a, joined to a chamber (pressure) or a body (position). */
static int check_ports(const pneu_netlist_def *d, int i, int pressure, char *why, size_t n,
                       int *port) {
  const pneu_component_def *c = &d->c[i];
  const char *given[] = {c->b, c->open, c->volume};
  const char *member[] = {"b", "open", "volume"};
  for (int k = 0; k < 3; ++k)
    if (given[k][0]) {
      *port = k == 0 ? 1 : 2;
      snprintf(why, n, "netlist.%s.%s: a %s takes no %s (its port a is the %s it reads)",
               c->name, member[k], c->type, member[k], pressure ? "chamber" : "body");
      return 0;
    }
  *port = 0;
  if (!c->a[0]) {
    snprintf(why, n, "netlist.%s.a: port joined to nothing (the %s it reads)", c->name,
             pressure ? "chamber" : "body");
    return 0;
  }
  const int j = pneu_net_def_find(d, c->a);
  const int ok = pressure ? j >= 0 && pneu_comp_kind_of(d->c[j].type) == PNEU_COMP_CHAMBER
                          : body_index(d, c->a) >= 0;
  if (!ok) {
    char what[48];
    snprintf(what, sizeof what, j < 0 ? "which is not a component" : "a %s", j < 0 ? "" : d->c[j].type);
    snprintf(why, n, "netlist.%s.a: joined to \"%s\", %s: a %s reads %s", c->name, c->a, what,
             c->type,
             pressure ? "a chamber's pressure" : "a body's position (a body of the netlist, "
                                                 "or carriage if it declares none)");
    return 0;
  }
  return 1;
}

static int check_pressure(const pneu_params *p, const pneu_netlist_def *d, int i,
                          const pneu_signals *s, char *why, size_t n, int *port) {
  (void)p, (void)s;
  if (!check_ports(d, i, 1, why, n, port)) return 0;
  const pneu_pswitch *ps = own(d, i);
  if (ps->p_off > ps->p_on) {
    *port = 2;
    snprintf(why, n, "netlist.%s.params.p_off: %g Pa is above p_on = %g Pa (the switch goes "
             "off at or below p_off, on at or above p_on)", d->c[i].name, ps->p_off, ps->p_on);
    return 0;
  }
  return 1;
}

static int check_position(const pneu_params *p, const pneu_netlist_def *d, int i,
                          const pneu_signals *s, char *why, size_t n, int *port) {
  (void)p, (void)s;
  return check_ports(d, i, 0, why, n, port);
}

const pneu_signal_ops pneu_pressure_switch_ops = {.outputs = outputs,
                                                  .check = check_pressure,
                                                  .nroots = pneu_signal_one_root,
                                                  .roots = roots,
                                                  .fire = fire,
                                                  .root_name = root_name,
                                                  .build = build_pressure};
const pneu_signal_ops pneu_limit_switch_ops = {.outputs = outputs,
                                               .check = check_position,
                                               .nroots = pneu_signal_one_root,
                                               .roots = roots,
                                               .fire = fire,
                                               .root_name = root_name,
                                               .build = build_position};

static const char *const side_names[] = {"above", "below", NULL};

const pneu_param_info pneu_pressure_switch_frag[] = {
    {"p_on", PNEU_PARAM_REAL, offsetof(pneu_pswitch, p_on), 4e5, 0, 1e8, PNEU_RANGE_MIN_OPEN, "Pa",
     "p_on", "", "assumed", "pressure (absolute) at or above which the switch goes on", NULL,
     PNEU_PARAM_GAUGE_OK, NULL},
    {"p_off", PNEU_PARAM_REAL, offsetof(pneu_pswitch, p_off), 3.8e5, 0, 1e8, PNEU_RANGE_MIN_OPEN,
     "Pa", "p_off", "", "assumed",
     "pressure (absolute) at or below which it goes off again, <= p_on (the hysteresis)", NULL,
     PNEU_PARAM_GAUGE_OK, NULL},
};
const size_t pneu_pressure_switch_nfrag =
    sizeof pneu_pressure_switch_frag / sizeof pneu_pressure_switch_frag[0];

const pneu_param_info pneu_limit_switch_frag[] = {
    PNEU_ROW_REAL("x", offsetof(pneu_lswitch, x), 0, -10, 10, 0, "m", "x_s", "", "assumed",
                  "position of the switch on the body's axis"),
    PNEU_ROW_REAL("hyst", offsetof(pneu_lswitch, hyst), 1e-4, 0, 1, 0, "m", "", "", "assumed",
                  "hysteresis: the body goes back by this much before the switch goes off"),
    PNEU_ROW_ENUM("side", offsetof(pneu_lswitch, side), 0, side_names, "", "", "assumed",
                  "above: on for x >= x_s (the body reaches it moving +x); below: on for x <= "
                  "x_s"),
};
const size_t pneu_limit_switch_nfrag =
    sizeof pneu_limit_switch_frag / sizeof pneu_limit_switch_frag[0];
