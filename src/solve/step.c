/*
 * The stepper (pneudrive/step.h): the drive with its PLC replaced by commands set from outside
 * between steps. It owns a pneu_sim (the same integrators, tolerances, event location and
 * failure messages as pneu_sim_run) and drives it through the solver layer's stepping entry
 * points (solve/sim_internal.h).
 *
 * The PLC's own switching is switched off by latching its commands B, C and D as issued: its
 * indicators are then constant (pneu_plc_roots gives +1 for a latched command) and never fire,
 * so the valve commands in pneu_plc change only here. The commands are discovered from the
 * circuit's gas network (netlist.h): each PLC output that an opening factor follows
 * (PNEU_SIG_PLC) or that energises an electric spool whose position an opening follows, named
 * after the netlist component of that opening (the edge's `via`).
 *
 * A command change is an event at the step boundary: the new commands are written into the
 * modes, the modes settled (pneu_circuit_settle: a spool pushed off its stop, the drive at rest
 * braked), and the integrator restarted at that time (pneu_sim_step_restart).
 */
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "circuit/circuit.h"
#include "pneudrive/step.h"
#include "solve/sim_internal.h"

typedef struct command {
  char name[PNEU_NETLIST_NAME + 16];
  const char *label;
  char label_buf[PNEU_NETLIST_NAME + 80]; /* a label naming its part */
  pneu_step_command_kind kind;
  pneu_plc_output out; /* SWITCH: the PLC field it sets */
  double value;        /* as set by the caller: 0/1, or the spool position in [-1, 1] */
  double applied;      /* as in the modes since the last boundary */
} command;

struct pneu_stepper {
  pneu_sim *sim;
  pneu_circuit *c; /* the simulator's */
  double t;
  int ncmd;
  command cmd[PNEU_STEP_MAX_COMMANDS];
  int dirty;  /* a command changed since the last restart */
  int failed; /* pneu_step_state */
  long events;
};

static const char *const out_field[PNEU_PLC_OUT_COUNT] = {"supply", "drain_fast", "drain",
                                                          "feed2",  "sensor",     "brake"};

/* What command o does (circuit: energising the spool of the part `via`, into buf of size n). */
static const char *out_label(pneu_plc_output o, int circuit, const char *via, char *buf,
                             size_t n) {
  switch (o) {
    case PNEU_PLC_OUT_SUPPLY:
      if (!circuit) return "supply to chamber 1 open (commands A on, C off)";
      snprintf(buf, n, "%s energised: supply to chamber 1, chamber 2 to exhaust (eq. 18)", via);
      return buf;
    case PNEU_PLC_OUT_DRAIN_FAST:
      return "fast drain path of chamber 2 open (A on, B off)";
    case PNEU_PLC_OUT_DRAIN: return "drain of chamber 2 allowed, both paths (A on, C off)";
    case PNEU_PLC_OUT_FEED2: return "jet sensor feed 2 open (listing f5; B on)";
    case PNEU_PLC_OUT_SENSOR:
      if (!circuit) return "jet sensor supplied through feed 1 (A on)";
      snprintf(buf, n, "%s energised: jet sensor supplied (eq. 17)", via);
      return buf;
    case PNEU_PLC_OUT_BRAKE: /* the PLC's own (its pilot solenoid) or the brake distributor's */
      snprintf(buf, n, circuit ? "%s's pilot solenoid on: pilot channel pressurised, brake (D on, "
                               "eq. 19)"
                               : "%s switched: brake (D on)", via);
      return buf;
    default: return "?";
  }
}

static int find_out(const pneu_stepper *sp, pneu_plc_output o) {
  for (int i = 0; i < sp->ncmd; ++i)
    if (sp->cmd[i].out == o) return i;
  return -1;
}

static void add_command(pneu_stepper *sp, pneu_plc_output o, const char *via) {
  if (o < 0 || o >= PNEU_PLC_OUT_COUNT || find_out(sp, o) >= 0 ||
      sp->ncmd >= PNEU_STEP_MAX_COMMANDS)
    return;
  command *cm = &sp->cmd[sp->ncmd++];
  snprintf(cm->name, sizeof cm->name, "%s.%s", via ? via : "?", out_field[o]); /* the part's */
  cm->label = out_label(o, sp->c->p.control.level == PNEU_LEVEL_CIRCUIT, via ? via : "?",
                        cm->label_buf, sizeof cm->label_buf);
  cm->kind = PNEU_STEP_SWITCH;
  cm->out = o;
}

/* The proportional Р2's spool position command (its ports follow the spool state u). */
static void add_spool(pneu_stepper *sp, const char *via) {
  for (int i = 0; i < sp->ncmd; ++i)
    if (sp->cmd[i].kind == PNEU_STEP_PROPORTIONAL) return;
  if (sp->ncmd >= PNEU_STEP_MAX_COMMANDS) return;
  command *cm = &sp->cmd[sp->ncmd++];
  snprintf(cm->name, sizeof cm->name, "%s.spool", via ? via : "?");
  cm->label = "proportional spool position command, -1 to 1 (+: supply to chamber 1, chamber 2 "
              "to exhaust); the stepper ramps to it at its rate limit";
  cm->kind = PNEU_STEP_PROPORTIONAL;
  cm->out = PNEU_PLC_OUT_COUNT;
}

/* The commands, in the order the network's edges first use them. */
static void discover(pneu_stepper *sp) {
  const pneu_circuit *c = sp->c;
  sp->ncmd = 0;
  for (int k = 0; k < c->net.nedges; ++k) {
    const pneu_edge *ed = &c->net.edge[k];
    for (int j = 0; j < ed->open.nf; ++j) {
      const pneu_factor *f = &ed->open.f[j];
      const char *via = ed->via[j] ? ed->via[j] : ed->via[0];
      if (f->kind == PNEU_SIG_PLC) {
        add_command(sp, (pneu_plc_output)f->arg, via);
      } else if (f->kind == PNEU_SIG_PROP && c->L.u >= 0) {
        add_spool(sp, via);
      } else if (f->kind == PNEU_SIG_SPOOL) {
        for (int i = 0; i < c->nspools; ++i)
          if (c->L.xs[i] == f->arg && c->spool_def[i].drive == PNEU_SPOOL_ELECTRIC)
            add_command(sp, c->spool_def[i].command, via);
      }
    }
  }
}

/* The PLC as a passive holder of commands: B, C, D latched (no indicator, no firing), every
 * valve command off, the phase the one they stand for (C: supply and drain closed). */
static void plc_external(pneu_circuit *c, double *y) {
  pneu_plc *plc = &c->m.plc;
  pneu_plc_hold_external(plc);
  for (int o = 0; o < PNEU_PLC_OUT_COUNT; ++o) *pneu_plc_output_field(plc, (pneu_plc_output)o) = 0;
  plc->phase = pneu_plc_external_phase(plc);
  if (c->L.u >= 0) { /* the proportional Р2: centred, its strategy done (no indicator fires) */
    y[c->L.u] = 0.0;
    c->m.prop = (pneu_prop_mode){.dir = 0, .target = 0.0, .speed = 1.0, .braked = 1};
  }
}

static void count_event(void *ud, const pneu_event *ev) {
  (void)ev;
  ++((pneu_stepper *)ud)->events;
}

static pneu_status start(pneu_stepper *sp, pneu_error *err) {
  pneu_circuit *c = sp->c;
  double *y = pneu_sim_state(sp->sim);
  pneu_event ev[PNEU_MAX_EVENTS_PER_STEP];
  pneu_circuit_initial(c, y);
  plc_external(c, y);
  (void)pneu_circuit_settle(c, 0.0, y, ev, 0);
  sp->t = 0.0;
  sp->dirty = 0;
  sp->events = 0;
  for (int i = 0; i < sp->ncmd; ++i) sp->cmd[i].value = sp->cmd[i].applied = 0.0;
  const pneu_status st = pneu_sim_step_restart(sp->sim, 0.0, 1, err);
  sp->failed = st != PNEU_OK;
  return st;
}

pneu_status pneu_stepper_create(pneu_stepper **out, const pneu_params *p, pneu_error *err) {
  *out = NULL;
  pneu_stepper *sp = calloc(1, sizeof *sp);
  if (!sp) return pneu_error_set(err, PNEU_ENOMEM, "out of memory");
  pneu_status st = pneu_sim_create(&sp->sim, p, err);
  if (st) {
    free(sp);
    return st;
  }
  sp->c = pneu_sim_circuit(sp->sim);
  discover(sp);
  if ((st = start(sp, err))) {
    pneu_stepper_destroy(sp);
    return st;
  }
  *out = sp;
  return PNEU_OK;
}

void pneu_stepper_destroy(pneu_stepper *sp) {
  if (!sp) return;
  pneu_sim_destroy(sp->sim);
  free(sp);
}

pneu_status pneu_stepper_reset(pneu_stepper *sp, pneu_error *err) { return start(sp, err); }

int pneu_stepper_command_count(const pneu_stepper *sp) { return sp->ncmd; }

pneu_status pneu_stepper_command_info(const pneu_stepper *sp, int i, pneu_step_command_info *out) {
  if (i < 0 || i >= sp->ncmd) return PNEU_EINVAL;
  *out = (pneu_step_command_info){.name = sp->cmd[i].name, .label = sp->cmd[i].label,
                                  .kind = sp->cmd[i].kind};
  return PNEU_OK;
}

int pneu_stepper_find_command(const pneu_stepper *sp, const char *name) {
  for (int i = 0; i < sp->ncmd; ++i)
    if (strcmp(sp->cmd[i].name, name) == 0) return i;
  return -1;
}

pneu_status pneu_stepper_set_command(pneu_stepper *sp, int i, double value, pneu_error *err) {
  if (i < 0 || i >= sp->ncmd)
    return pneu_error_set(err, PNEU_EINVAL, "command %d: no such command (the stepper has %d)", i,
                          sp->ncmd);
  if (!isfinite(value))
    return pneu_error_set(err, PNEU_EINVAL, "command %s: value not finite", sp->cmd[i].name);
  command *cm = &sp->cmd[i];
  if (cm->kind == PNEU_STEP_PROPORTIONAL && (value < -1.0 || value > 1.0))
    return pneu_error_set(err, PNEU_ERANGE, "command %s: %g is out of range [-1, 1]", cm->name,
                          value);
  const double v = cm->kind == PNEU_STEP_SWITCH ? (value > 0.5 ? 1.0 : 0.0) : value;
  if (v != cm->value) {
    cm->value = v;
    sp->dirty = 1;
  }
  return PNEU_OK;
}

double pneu_stepper_command(const pneu_stepper *sp, int i) {
  return i >= 0 && i < sp->ncmd ? sp->cmd[i].value : NAN;
}

/* The phase the commands stand for: the PLC's valve commands' (pneu_plc_external_phase, as the
 * model API reports it); with the proportional Р2, unless the brake is commanded, its spool
 * command's as in an afe run: A towards +1, F (the phase B) towards -1, C centred. */
static int external_phase(const pneu_circuit *c) {
  if (c->L.u < 0 || c->m.plc.brake) return pneu_plc_external_phase(&c->m.plc);
  return c->m.prop.target > 0 ? PNEU_PHASE_ACCEL
         : c->m.prop.target < 0 ? PNEU_PHASE_SLOW
                                : PNEU_PHASE_CLOSED;
}

/* The commands into the modes at the current time: an event at the step boundary. */
static pneu_status apply_commands(pneu_stepper *sp, pneu_error *err) {
  pneu_circuit *c = sp->c;
  double *y = pneu_sim_state(sp->sim);
  int changed = 0;
  for (int i = 0; i < sp->ncmd; ++i) {
    command *cm = &sp->cmd[i];
    if (cm->value == cm->applied) continue;
    cm->applied = cm->value;
    changed = 1;
    if (cm->kind == PNEU_STEP_SWITCH) {
      *pneu_plc_output_field(&c->m.plc, cm->out) = cm->value > 0.5;
    } else { /* the stepper motor: a ramp to the position rounded to whole steps (propvalve.c) */
      const double q = pneu_prop_quantize(&c->p.control.prop, cm->value);
      const double now = y[c->L.u];
      c->m.prop.target = q;
      c->m.prop.dir = q > now ? 1 : q < now ? -1 : 0;
      c->m.prop.speed = 1.0;
    }
  }
  sp->dirty = 0;
  if (!changed) return PNEU_OK;
  /* the phase follows the commands, as in the model API, until the carriage rests braked */
  if (!c->m.stopped) c->m.plc.phase = external_phase(c);
  pneu_event ev[PNEU_MAX_EVENTS_PER_STEP];
  sp->events += 1 + pneu_circuit_settle(c, sp->t, y, ev, 0);
  return pneu_sim_step_restart(sp->sim, sp->t, 0, err);
}

pneu_status pneu_stepper_advance(pneu_stepper *sp, double t, pneu_error *err) {
  if (sp->failed)
    return pneu_error_set(err, PNEU_ESOLVER,
                          "the stepper failed at t = %.9g s before; reset it to go on", sp->t);
  if (!isfinite(t) || t < sp->t)
    return pneu_error_set(err, PNEU_EINVAL, "advance to t = %.9g s: not after the current %.9g s",
                          t, sp->t);
  pneu_status st = sp->dirty ? apply_commands(sp, err) : PNEU_OK;
  if (!st && t > sp->t) st = pneu_sim_step_to(sp->sim, &sp->t, t, count_event, sp, err);
  if (st) sp->failed = PNEU_STEP_FAILED;
  return st;
}

double pneu_stepper_time(const pneu_stepper *sp) { return sp->t; }

void pneu_stepper_outputs(const pneu_stepper *sp, pneu_step_outputs *o) {
  const pneu_circuit *c = sp->c;
  const double *y = pneu_sim_state(sp->sim);
  const pneu_layout *L = &c->L;
  double dd[2]; /* the ДД's readings */
  pneu_circuit_dd(c, y, dd);
  *o = (pneu_step_outputs){.t = sp->t,
                           .x = y[pneu_circuit_cx(c)],
                           .v = y[pneu_circuit_cv(c)],
                           .dd_slow = dd[0],
                           .dd_brake = dd[1],
                           .brake_engaged = c->m.alpha[0],
                           .at_rest = c->m.body[c->ctl] == PNEU_BODY_STICK,
                           .at_end_stop = c->m.contact[c->ctl],
                           .spool = L->u >= 0 ? y[L->u] : 0.0,
                           .state = sp->failed,
                           .events = sp->events};
}

int pneu_stepper_pressure_count(const pneu_stepper *sp) {
  int n = 0;
  for (int i = 0; i < PNEU_NET_MAX_CHAMBERS && n < PNEU_STEP_MAX_PRESSURES; ++i)
    if (sp->c->state_buf[i][0][0]) ++n;
  return n;
}

const char *pneu_stepper_body(const pneu_stepper *sp) {
  return sp->c->ctl > 0 ? sp->c->body[sp->c->ctl].name : NULL;
}

const char *pneu_stepper_pressure_name(const pneu_stepper *sp, int i) {
  return i >= 0 && i < pneu_stepper_pressure_count(sp) ? sp->c->state_buf[i][1] : NULL;
}

double pneu_stepper_pressure(const pneu_stepper *sp, int i) {
  if (i < 0 || i >= pneu_stepper_pressure_count(sp)) return NAN;
  return pneu_sim_state(sp->sim)[sp->c->state_ip[i]];
}

/* The edge of flow i (the i-th flow column of the circuit), -1 if none. */
static int flow_edge(const pneu_stepper *sp, int i) {
  for (int k = 0; k < sp->c->nextra; ++k)
    if (sp->c->extra_temp[k] == PNEU_EXTRA_FLOW && i-- == 0) return sp->c->extra_node[k];
  return -1;
}

int pneu_stepper_flow_count(const pneu_stepper *sp) {
  int n = 0;
  while (flow_edge(sp, n) >= 0) ++n;
  return n;
}

const char *pneu_stepper_flow_name(const pneu_stepper *sp, int i) {
  const int k = flow_edge(sp, i);
  return k >= 0 ? sp->c->net.edge[k].name : NULL;
}

double pneu_stepper_flow(const pneu_stepper *sp, int i) {
  const int k = flow_edge(sp, i);
  if (k < 0) return NAN;
  pneu_eval e;
  pneu_circuit_eval(sp->c, pneu_sim_state(sp->sim), &e);
  return e.G[k];
}

void pneu_stepper_trace_row(const pneu_stepper *sp, double *row) {
  /* the standard columns only (a netlist's extra ones follow them in a trace: PNEU_COL_MAX) */
  double full[PNEU_COL_MAX];
  pneu_circuit_output(sp->c, sp->t, pneu_sim_state(sp->sim), full);
  memcpy(row, full, sizeof(double) * PNEU_COL_COUNT);
}

void pneu_stepper_stats(pneu_stepper *sp, pneu_stats *out) { pneu_sim_stats(sp->sim, out); }
