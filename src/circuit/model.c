/*
 * The drive at the model-exchange level (include/pneudrive/model.h): the circuit's states,
 * derivatives, event indicators and event handling (circuit.c, eqs. 1-20) behind a public API
 * with no solver, plus the table of variables an FMU exposes. Nothing here integrates: the
 * importer (or src/solve/model_cvode.c for co-simulation) does.
 *
 * The event update finds the crossed indicators itself, by comparing their signs with those
 * the caller took after the previous update (FMI 3.0's fmi3EnterEventMode carries no root
 * information), and hands them to pneu_circuit_handle, the same function the solver layer
 * calls at a root CVODE located; a fixed-step importer is past the crossing by up to one step,
 * where the switches follow the sign of their indicators (circuit.c, follow_sign).
 *
 * External commands: the PLC's latches are set (its indicators then stay at +1 and it issues
 * nothing) and the valve command fields it would write are the inputs'.
 */
#include "pneudrive/model.h"

#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "circuit/circuit.h"
#include "circuit/jacobian.h"
#include "circuit/model_jacobian.h"
#include "circuit/sources.h"
#include "circuit/types.h"

#define MAX_VARS 2048
/* An instance's own parameter's key, "netlist.NAME.KEY". */
#define OWN_KEY (PNEU_NETLIST_NAME + 48)
/* Most fragment entries of one instance (value references VR_OWN + 100 i + k). */
#define OWN_PER_COMP 100

/* Value references: fixed bases per kind, so that a variable keeps its reference across the
 * parameter sets of one layout (time 0). */
enum {
  VR_INPUT = 1,           /* + pneu_model_input */
  VR_EXTERNAL = 9,
  VR_BRAKE_ENGAGED = 10,
  VR_STOPPED = 11,
  VR_SENSOR = 12,         /* + 0 (P3 - P4), 1 (P4 - p_a) */
  VR_OUTPUT = 100,        /* + trace column (< PNEU_COL_MAX) */
  VR_STATE = 1000,        /* + state index */
  VR_DERIVATIVE = 2000,   /* + state index */
  VR_INDICATOR = 3000,    /* + indicator index */
  VR_PARAM = 10000,       /* + index in the parameter table */
  VR_OWN = 20000          /* + OWN_PER_COMP x component + entry of its type's fragment */
};
_Static_assert(VR_OUTPUT + PNEU_COL_MAX <= VR_STATE && PNEU_MAX_STATES <= 1000 &&
                   PNEU_MAX_ROOTS <= 1000, "value reference ranges overlap");

struct pneu_model {
  pneu_circuit c;
  pneu_params p; /* the accepted parameters (carriage.F_ext: the input's start value) */
  double in[PNEU_INPUT_COUNT];
  int external;
  unsigned used; /* bit per command input: a valve of the netlist reads it */
  char ind_name[PNEU_MAX_ROOTS][64];
  char der_name[PNEU_MAX_STATES][PNEU_NETLIST_NAME + 8];
  char ind_var[PNEU_MAX_ROOTS][32];
  char state_desc[PNEU_MAX_STATES][80];
  int ncols;
  pneu_column_info cols[PNEU_COL_MAX]; /* the trace columns: the outputs */
  int nvars;
  pneu_model_var var[MAX_VARS];
  int nparams; /* the parameters the variables of kind PNEU_VARK_PARAM index */
  pneu_param_info param[MAX_VARS];
  char own_key[MAX_VARS][OWN_KEY]; /* the keys of the instances' own (param[i].key) */
};

static const struct {
  const char *name, *unit, *desc;
  int plc; /* pneu_plc_output, -1 for the force */
} inputs[PNEU_INPUT_COUNT] = {
    {"F_ext", "N", "external force on the carriage F_вн, towards -x (eq. 1)", -1},
    {"cmd_supply", "",
     "valve command: supply (program: the main distributor's supply port; circuit: its spool "
     "energised)", PNEU_PLC_OUT_SUPPLY},
    {"cmd_drain_fast", "", "valve command: open drain path (program level)",
     PNEU_PLC_OUT_DRAIN_FAST},
    {"cmd_drain", "", "valve command: drain allowed (program level)", PNEU_PLC_OUT_DRAIN},
    {"cmd_feed2", "", "valve command: jet sensor feed 2, the listing's f5 (program level)",
     PNEU_PLC_OUT_FEED2},
    {"cmd_sensor", "", "valve command: the jet sensor's supply distributor", PNEU_PLC_OUT_SENSOR},
    {"cmd_brake", "", "valve command: brake (the brake distributor switched / pilot pressurised)",
     PNEU_PLC_OUT_BRAKE},
};

const char *pneu_model_input_name(pneu_model_input in) {
  return (unsigned)in < PNEU_INPUT_COUNT ? inputs[in].name : NULL;
}
const char *pneu_model_input_unit(pneu_model_input in) {
  return (unsigned)in < PNEU_INPUT_COUNT ? inputs[in].unit : NULL;
}
const char *pneu_model_input_desc(pneu_model_input in) {
  return (unsigned)in < PNEU_INPUT_COUNT ? inputs[in].desc : NULL;
}

/* Which PLC outputs the circuit reads: opening factors of the edges and the electric spools. */
static unsigned used_commands(const pneu_circuit *c) {
  unsigned plc = 0, used = 0;
  for (int k = 0; k < c->net.nedges; ++k)
    for (int f = 0; f < c->net.edge[k].open.nf; ++f)
      if (c->net.edge[k].open.f[f].kind == PNEU_SIG_PLC) plc |= 1u << c->net.edge[k].open.f[f].arg;
  for (int i = 0; i < c->nspools; ++i)
    if (c->spool_def[i].drive == PNEU_SPOOL_ELECTRIC) plc |= 1u << c->spool_def[i].command;
  plc |= 1u << PNEU_PLC_OUT_BRAKE; /* the end of the cycle (check_stopped) reads it too */
  for (int i = 1; i < PNEU_INPUT_COUNT; ++i)
    if (plc & (1u << inputs[i].plc)) used |= 1u << i;
  return used;
}

/* External commands into the PLC's fields, the PLC disarmed; the phase follows the commands. */
static void apply_commands(pneu_model *m) {
  pneu_plc *plc = &m->c.m.plc;
  if (!m->external) return;
  pneu_plc_hold_external(plc);
  for (int i = 1; i < PNEU_INPUT_COUNT; ++i) *pneu_plc_output_field(plc, (pneu_plc_output)inputs[i].plc) = m->in[i] != 0.0;
  if (!m->c.m.stopped) plc->phase = pneu_plc_external_phase(plc);
}

/* The name of the netlist's part of role `role` (a proportional one if prop), "?" if none. */
static const char *part_name(const pneu_circuit *c, pneu_part_role role, int prop) {
  pneu_part_ref parts[PNEU_NETLIST_MAX];
  const int n = pneu_parts_list(&c->p, &c->p.netlist, parts, PNEU_NETLIST_MAX);
  for (int i = 0; i < n; ++i)
    if (parts[i].type->part->role == role && (parts[i].type->part->proportional > 0) == prop)
      return parts[i].name;
  return "?";
}

static void name_indicators(pneu_model *m) {
  const pneu_circuit *c = &m->c;
  /* the PLC's thresholds, the brake's and the proportional valve's, named after their parts */
  static const char *plc_names[PNEU_PLC_NROOTS] = {"B (slow down)", "D (brake)",
                                                   "C (supply and drain closed)"};
  const char *plc = part_name(c, PNEU_PART_CONTROLLER, 0);
  for (int i = 0; i < c->nroots; ++i) snprintf(m->ind_name[i], sizeof m->ind_name[i], "?");
  for (int k = 0; k < c->nbodies; ++k) { /* each body's, after its name (the first "carriage") */
    const int r = c->body[k].root, rs = c->body[k].root_stop;
    const char *b = c->body[k].who;
    snprintf(m->ind_name[r], sizeof m->ind_name[0], "%.24s stick/slip: speed or breakaway +x", b);
    snprintf(m->ind_name[r + 1], sizeof m->ind_name[0], "%.24s stick/slip: breakaway -x", b);
    snprintf(m->ind_name[rs], sizeof m->ind_name[0], "%.24s low end stop (x)", b);
    snprintf(m->ind_name[rs + 1], sizeof m->ind_name[0], "%.24s high end stop (L - x)", b);
  }
  for (int i = 0; i < PNEU_PLC_NROOTS; ++i)
    snprintf(m->ind_name[c->root_plc + i], sizeof m->ind_name[0], "%s %s", plc, plc_names[i]);
  for (int k = 0; k < c->nbrakes; ++k) { /* each brake's, after its name and its chamber */
    const pneu_cbrake *br = &c->brake[k];
    const char *channel = "?";
    for (int i = 0; i < c->net.nnodes; ++i)
      if (c->net.node[i].kind == PNEU_NODE_CHAMBER && c->net.node[i].ch.ip == br->ip)
        channel = c->net.node[i].name;
    if (br->ix < 0)
      snprintf(m->ind_name[br->root], sizeof m->ind_name[0],
               "%s engagement: %.24s - p_a - p_engage", br->name, channel);
    else
      for (int w = 0; w < 2; ++w)
        snprintf(m->ind_name[br->root + w], sizeof m->ind_name[0],
                 "%.24s piston: stick/slip or stop %d", br->who, w);
  }
  if (c->root_spool >= 0)
    for (int i = 0; i < c->nspools; ++i)
      for (int w = 0; w < 2; ++w)
        snprintf(m->ind_name[c->root_spool + 2 * i + w], sizeof m->ind_name[0],
                 "%s: stick/slip or stop %d", c->spool_def[i].who, w);
  for (int k = 0; k < c->net.nedges; ++k)
    if (c->root_edge[k] >= 0)
      snprintf(m->ind_name[c->root_edge[k]], sizeof m->ind_name[0], "%s: %s",
               c->net.edge[k].name, c->net.edge[k].ops->switch_name);
  static const char *prop_names[4] = {"end of the ramp", "dead band +", "dead band -",
                                      "control strategy"};
  const char *prop = part_name(c, PNEU_PART_DISTRIBUTOR, 1);
  if (c->root_prop >= 0)
    for (int i = 0; i < 4 && c->root_prop + i < c->nroots; ++i)
      snprintf(m->ind_name[c->root_prop + i], sizeof m->ind_name[0], "proportional %s: %s", prop,
               prop_names[i]);
  for (int i = 0; i < c->nvalves; ++i) {
    const char *v = pneu_valve_state_name(c->valve_out[i]) + 5;
    snprintf(m->ind_name[c->root_valve + PNEU_VALVE_NROOTS * i], sizeof m->ind_name[0],
             "valve %s: switching delay", v);
    snprintf(m->ind_name[c->root_valve + PNEU_VALVE_NROOTS * i + 1], sizeof m->ind_name[0],
             "valve %s: end of the stepper's ramp", v);
  }
  for (int k = 0; k < c->ndirvalves; ++k) pneu_dirvalve_root_names(c, k, m->ind_name);
  pneu_lift_root_names(c, m->ind_name);
  for (int r = 0; r < c->nroots; ++r) /* the signal sources' (signals.h) */
    (void)pneu_signals_root_name(c, r, m->ind_name[r], sizeof m->ind_name[0]);
}

/* What each state is, for its description. */
static void describe_states(pneu_model *m) {
  const pneu_circuit *c = &m->c;
  const pneu_layout *L = &c->L;
  for (int i = 0; i < c->L.n; ++i)
    snprintf(m->state_desc[i], sizeof m->state_desc[i], "continuous state %s [%s]",
             c->state_name[i], c->state_unit[i]);
  for (int k = 0; k < c->nbodies; ++k) { /* the first body is the carriage of eq. (1) */
    const pneu_cbody *b = &c->body[k];
    if (k == 0) {
      snprintf(m->state_desc[b->ix], sizeof m->state_desc[0], "carriage position x (eq. 1)");
      snprintf(m->state_desc[b->iv], sizeof m->state_desc[0], "carriage speed v (eq. 1)");
      continue;
    }
    snprintf(m->state_desc[b->ix], sizeof m->state_desc[0], "position of body %s (eq. 1)", b->name);
    snprintf(m->state_desc[b->iv], sizeof m->state_desc[0], "speed of body %s (eq. 1)", b->name);
  }
  for (int i = 0; i < c->net.nnodes; ++i) {
    const pneu_node *nd = &c->net.node[i];
    if (nd->kind != PNEU_NODE_CHAMBER) continue;
    snprintf(m->state_desc[nd->ch.ip], sizeof m->state_desc[0],
             "pressure of chamber %s, absolute (eqs. 10-16)", nd->name);
    if (nd->iT >= 0)
      snprintf(m->state_desc[nd->iT], sizeof m->state_desc[0],
               "temperature of chamber %s (energy balance)", nd->name);
  }
  for (int i = 0; i < c->nspools; ++i) {
    snprintf(m->state_desc[L->xs[i]], sizeof m->state_desc[0], "%s position (eqs. 17-20)",
             c->spool_def[i].who);
    snprintf(m->state_desc[L->vs[i]], sizeof m->state_desc[0], "%s speed (eqs. 17-20)",
             c->spool_def[i].who);
  }
  for (int k = 0; k < c->nbrakes; ++k) { /* the spring-applied brakes' pistons */
    const pneu_cbrake *br = &c->brake[k];
    if (br->ix < 0) continue;
    snprintf(m->state_desc[br->ix], sizeof m->state_desc[0], "%.24s piston position x_т (eq. 3)",
             br->who);
    snprintf(m->state_desc[br->iv], sizeof m->state_desc[0], "%.24s piston speed (eq. 3)",
             br->who);
  }
}

/* Parameters that may change during a run: they enter no derived constant that a state
 * depends on (thresholds, friction, brake force ratios). */
static int tunable_key(const char *key) {
  static const char *keys[] = {"control.x_slow", "control.x_brake", "control.x_close",
                               "control.x_target", "control.dp_slow", "control.dp_brake",
                               "carriage.k_visc", "carriage.F_coulomb", "carriage.F_static",
                               "brake.k_t", "brake.mu", "brake.p_engage"};
  for (size_t i = 0; i < sizeof keys / sizeof keys[0]; ++i)
    if (strcmp(key, keys[i]) == 0) return 1;
  return 0;
}

/* The key of the table's group field (carriage.*, brake.*) at the place of the engine's body's
 * or brake's own parameter at offset off in p, NULL if off is none of theirs. */
static const char *group_key_at(const pneu_params *p, size_t off) {
  const size_t inst[2] = {pneu_engine_body_offset(p), pneu_engine_brake_offset(p)};
  const size_t group[2] = {offsetof(pneu_params, carriage), offsetof(pneu_params, brake)};
  const size_t size[2] = {sizeof(pneu_carriage_params), sizeof(pneu_brake_params)};
  size_t count;
  const pneu_param_info *tab = pneu_param_table(&count);
  for (int k = 0; k < 2; ++k)
    if (off >= inst[k] && off < inst[k] + size[k])
      for (size_t i = 0; i < count; ++i)
        if (tab[i].offset == group[k] + (off - inst[k])) return tab[i].key;
  return NULL;
}

/* tunable_key of the parameter, an instance's own as its group's key. */
static int tunable(const pneu_params *p, const pneu_param_info *in) {
  if (tunable_key(in->key)) return 1;
  const char *g = strncmp(in->key, "netlist.", 8) == 0 ? group_key_at(p, in->offset) : NULL;
  return g && tunable_key(g);
}

/* Parameters the FMU does not expose: the run's own settings (an importer sets the interval and
 * the output), the force (an input), the tables (in resources/). */
static int exposed(const pneu_params *p, const pneu_param_info *in) {
  if (in->kind == PNEU_PARAM_TABLE) return 0;
  const char *g = strncmp(in->key, "netlist.", 8) == 0 ? group_key_at(p, in->offset) : in->key;
  if (g && strcmp(g, "carriage.F_ext") == 0) return 0; /* the body's, the input's (its own too) */
  /* a group no instance reads (carriage.* with a body of its own): its instance's are */
  if (strncmp(in->key, "netlist.", 8) != 0 && pneu_param_alias(p, in->key, NULL, NULL) >= 0)
    return 0;
  if (strncmp(in->key, "sim.", 4) == 0)
    return strcmp(in->key, "sim.rtol") == 0 || strcmp(in->key, "sim.atol") == 0 ||
           strcmp(in->key, "sim.max_step") == 0;
  return 1;
}

/* The value of entry in in the struct at base (its offset is from there). */
static double field_value(const void *base, const pneu_param_info *in) {
  const void *f = (const char *)base + in->offset;
  return in->kind == PNEU_PARAM_ENUM ? (double)*(const int *)f : *(const double *)f;
}

static double param_value(const pneu_params *p, const pneu_param_info *in) {
  return field_value(p, in);
}

static const char *si_unit(const char *u) { return !u || strcmp(u, "1") == 0 ? "" : u; }

static pneu_model_var *add_var(pneu_model *m, unsigned vr, const char *name, const char *unit,
                               const char *desc, pneu_var_type type, pneu_var_causality caus,
                               pneu_var_variability vary, pneu_var_kind kind, int index) {
  if (m->nvars >= MAX_VARS) return NULL;
  pneu_model_var *v = &m->var[m->nvars++];
  *v = (pneu_model_var){.vr = vr, .name = name, .unit = si_unit(unit), .desc = desc ? desc : "",
                        .type = type, .causality = caus, .variability = vary, .kind = kind,
                        .index = index, .derivative_of = -1};
  return v;
}

/* Does the parameter choose the structure (states, indicators)? An enum (a flow law, a brake
 * type) or a whole number (a line's segments). */
static int structural(const pneu_param_info *in) {
  return in->kind == PNEU_PARAM_ENUM || (in->flags & PNEU_PARAM_WHOLE);
}

/* A parameter as a variable (one that chooses the structure: a constant of this FMU); in->key
 * must outlive the model. */
static void add_param(pneu_model *m, unsigned vr, const pneu_param_info *in) {
  if (m->nparams >= MAX_VARS) return;
  const int is_enum = in->kind == PNEU_PARAM_ENUM, fixed = structural(in);
  pneu_model_var *v =
      add_var(m, vr, in->key, is_enum ? "" : in->unit, in->desc,
              is_enum ? PNEU_VAR_INT32 : PNEU_VAR_FLOAT64,
              fixed ? PNEU_CAUS_LOCAL : PNEU_CAUS_PARAMETER,
              fixed ? PNEU_VARY_CONSTANT : tunable(&m->p, in) ? PNEU_VARY_TUNABLE : PNEU_VARY_FIXED,
              PNEU_VARK_PARAM, m->nparams);
  if (!v) return;
  m->param[m->nparams++] = *in;
  v->start = param_value(&m->p, in);
  v->has_start = 1;
}

static void build_vars(pneu_model *m) {
  const pneu_circuit *c = &m->c;
  m->nvars = 0;
  add_var(m, 0, "time", "s", "simulation time", PNEU_VAR_FLOAT64, PNEU_CAUS_INDEPENDENT,
          PNEU_VARY_CONTINUOUS, PNEU_VARK_TIME, 0);
  pneu_model_var *v;
  if ((v = add_var(m, VR_INPUT, inputs[0].name, inputs[0].unit, inputs[0].desc, PNEU_VAR_FLOAT64,
                   PNEU_CAUS_INPUT, PNEU_VARY_CONTINUOUS, PNEU_VARK_INPUT, 0))) {
    v->start = pneu_circuit_body(&m->c)->F_ext; /* the engine's body's (body.c) */
    v->has_start = 1;
  }
  pneu_plc start;
  pneu_plc_start(&start, m->p.control.level);
  for (int i = 1; i < PNEU_INPUT_COUNT; ++i)
    if ((m->used & (1u << i)) &&
        (v = add_var(m, VR_INPUT + (unsigned)i, inputs[i].name, "", inputs[i].desc, PNEU_VAR_BOOLEAN,
                     PNEU_CAUS_INPUT, PNEU_VARY_DISCRETE, PNEU_VARK_INPUT, i))) {
      v->start = *pneu_plc_output_field(&start, (pneu_plc_output)inputs[i].plc);
      v->has_start = 1;
    }
  if ((v = add_var(m, VR_EXTERNAL, "external_commands", "",
                   "valve commands from the cmd_* inputs (true) or from the PLC (false)",
                   PNEU_VAR_BOOLEAN, PNEU_CAUS_PARAMETER, PNEU_VARY_FIXED, PNEU_VARK_EXTERNAL,
                   0))) {
    v->start = 0;
    v->has_start = 1;
  }
  for (int col = 1; col < m->ncols; ++col) {
    const int discrete = col == PNEU_COL_STAGE || col == PNEU_COL_MODE;
    add_var(m, VR_OUTPUT + (unsigned)col, m->cols[col].name, m->cols[col].unit,
            m->cols[col].desc, discrete ? PNEU_VAR_INT32 : PNEU_VAR_FLOAT64, PNEU_CAUS_OUTPUT,
            discrete ? PNEU_VARY_DISCRETE : PNEU_VARY_CONTINUOUS, PNEU_VARK_OUTPUT, col);
  }
  add_var(m, VR_BRAKE_ENGAGED, "brake_engaged", "", "the brake is engaged (α = 1, eq. 1)",
          PNEU_VAR_BOOLEAN, PNEU_CAUS_OUTPUT, PNEU_VARY_DISCRETE, PNEU_VARK_BRAKE_ENGAGED, 0);
  add_var(m, VR_STOPPED, "stopped", "",
          "the carriage is at rest with the brake engaged (end of cycle)", PNEU_VAR_BOOLEAN,
          PNEU_CAUS_OUTPUT, PNEU_VARY_DISCRETE, PNEU_VARK_STOPPED, 0);
  add_var(m, VR_SENSOR, "dd_slow_Pa", "Pa",
          "jet sensor output read by the pressure sensor ДД: P3 - P4 (the PLC's slow-down "
          "signal at the circuit level)", PNEU_VAR_FLOAT64, PNEU_CAUS_OUTPUT,
          PNEU_VARY_CONTINUOUS, PNEU_VARK_SENSOR, 0);
  add_var(m, VR_SENSOR + 1, "dd_brake_Pa", "Pa",
          "jet sensor output read by the pressure sensor ДД: P4 - p_a (the PLC's brake signal "
          "at the circuit level)", PNEU_VAR_FLOAT64, PNEU_CAUS_OUTPUT, PNEU_VARY_CONTINUOUS,
          PNEU_VARK_SENSOR, 1);
  const int first_state = m->nvars;
  for (int i = 0; i < c->L.n; ++i)
    add_var(m, VR_STATE + (unsigned)i, c->state_name[i], c->state_unit[i], m->state_desc[i],
            PNEU_VAR_FLOAT64, PNEU_CAUS_LOCAL, PNEU_VARY_CONTINUOUS, PNEU_VARK_STATE, i);
  for (int i = 0; i < c->L.n; ++i) {
    snprintf(m->der_name[i], sizeof m->der_name[i], "der(%s)", c->state_name[i]);
    const char *u = c->state_unit[i];
    const char *du = strcmp(u, "m") == 0     ? "m/s"
                     : strcmp(u, "m/s") == 0 ? "m/s^2"
                     : strcmp(u, "Pa") == 0  ? "Pa/s"
                     : strcmp(u, "K") == 0   ? "K/s"
                                             : "";
    if ((v = add_var(m, VR_DERIVATIVE + (unsigned)i, m->der_name[i], du, "derivative of the state",
                     PNEU_VAR_FLOAT64, PNEU_CAUS_LOCAL, PNEU_VARY_CONTINUOUS,
                     PNEU_VARK_DERIVATIVE, i)))
      v->derivative_of = first_state + i;
  }
  for (int i = 0; i < c->nroots; ++i) {
    snprintf(m->ind_var[i], sizeof m->ind_var[i], "event_indicator[%d]", i);
    add_var(m, VR_INDICATOR + (unsigned)i, m->ind_var[i], "", m->ind_name[i], PNEU_VAR_FLOAT64,
            PNEU_CAUS_LOCAL, PNEU_VARY_CONTINUOUS, PNEU_VARK_INDICATOR, i);
  }
  size_t count;
  const pneu_param_info *tab = pneu_param_table(&count);
  m->nparams = 0;
  for (size_t i = 0; i < count; ++i)
    if (exposed(&m->p, &tab[i])) add_param(m, VR_PARAM + (unsigned)i, &tab[i]);
  /* the instances' own parameters (an inline "params" or --set netlist.NAME.KEY): their type's
   * fragment, as the drive's table has them (pneu_param_lookup) */
  const pneu_netlist_def *d = &m->p.netlist;
  for (int i = 0; i < d->n; ++i) {
    const pneu_comp_type *t = pneu_comp_type_find(d->c[i].type);
    if (!d->c[i].own || !t || !t->frag) continue;
    for (size_t k = 0; k < *t->nfrag && k < OWN_PER_COMP; ++k) {
      if (m->nparams >= MAX_VARS) continue;
      pneu_param_info in;
      pneu_comp_own_info(&m->p, i, &t->frag[k], "", m->own_key[m->nparams], OWN_KEY, &in);
      if (!exposed(&m->p, &in)) continue;
      add_param(m, VR_OWN + (unsigned)(OWN_PER_COMP * i) + (unsigned)k, &in);
    }
  }
}

pneu_status pneu_model_create(pneu_model **out, const pneu_params *p, pneu_error *err) {
  if (!out || !p) return pneu_error_set(err, PNEU_EINVAL, "model: no output or no parameters");
  *out = NULL;
  pneu_status st = pneu_params_validate(p, err);
  if (st) return st;
  pneu_model *m = calloc(1, sizeof *m);
  if (!m) return pneu_error_set(err, PNEU_ENOMEM, "out of memory");
  m->p = *p;
  pneu_circuit_init(&m->c, p);
  m->in[PNEU_INPUT_F_EXT] = pneu_circuit_body(&m->c)->F_ext; /* the body's (its own, or carriage.F_ext) */
  pneu_plc start;
  pneu_plc_start(&start, p->control.level);
  for (int i = 1; i < PNEU_INPUT_COUNT; ++i) m->in[i] = *pneu_plc_output_field(&start, (pneu_plc_output)inputs[i].plc);
  m->used = used_commands(&m->c);
  m->ncols = pneu_circuit_columns(&m->c, m->cols, PNEU_COL_MAX);
  name_indicators(m);
  describe_states(m);
  build_vars(m);
  *out = m;
  return PNEU_OK;
}

void pneu_model_destroy(pneu_model *m) { free(m); }

const pneu_params *pneu_model_params(const pneu_model *m) { return &m->p; }

/* The netlists are the same but for the values of the instances' own parameters (those that
 * choose the structure are constants of the model: its variables cannot change them). */
static int same_netlist(const pneu_netlist_def *a, const pneu_netlist_def *b) {
  if (a->n != b->n) return 0;
  for (int i = 0; i < a->n; ++i) {
    const pneu_component_def *x = &a->c[i], *y = &b->c[i];
    if (memcmp(x, y, offsetof(pneu_component_def, own_params)) != 0) return 0;
    const pneu_comp_type *t = x->own ? pneu_comp_type_find(x->type) : NULL;
    for (size_t k = 0; t && t->frag && k < *t->nfrag; ++k)
      if (structural(&t->frag[k]) &&
          field_value(&x->own_params, &t->frag[k]) != field_value(&y->own_params, &t->frag[k]))
        return 0;
  }
  return 1;
}

/* The parameters that choose the states and indicators. */
static int same_layout(const pneu_params *a, const pneu_params *b) {
  return a->control.level == b->control.level &&
         pneu_engine_brake(a)->type == pneu_engine_brake(b)->type &&
         a->gas.thermal == b->gas.thermal && same_netlist(&a->netlist, &b->netlist);
}

/* The circuit is built once per parameter set: m->c was built from m->p (pneu_circuit_init
 * derives everything but the modes from the parameters and nothing but the modes and the input
 * F_ext changes after), so the same parameters need no rebuild. Byte for byte: a difference in
 * padding or a -0 only costs a rebuild. */
static int same_params(const pneu_params *a, const pneu_params *b) {
  return memcmp(a, b, sizeof *a) == 0;
}

pneu_status pneu_model_set_params(pneu_model *m, const pneu_params *p, pneu_error *err) {
  pneu_status st = pneu_params_validate(p, err);
  if (st) return st;
  if (!same_layout(p, &m->p))
    return pneu_error_set(err, PNEU_ECONSIST,
                          "model: the level, brake type, thermal model and netlist are fixed "
                          "once the model is built");
  if (!same_params(p, &m->p)) {
    const pneu_modes modes = m->c.m;
    pneu_circuit_init(&m->c, p);
    m->c.m = modes;
    m->p = *p;
  }
  pneu_circuit_body_mut(&m->c)->F_ext = m->in[PNEU_INPUT_F_EXT];
  return PNEU_OK;
}

int pneu_model_state_count(const pneu_model *m) { return m->c.L.n; }
const char *pneu_model_state_name(const pneu_model *m, int i) {
  return i >= 0 && i < m->c.L.n ? m->c.state_name[i] : NULL;
}
const char *pneu_model_state_unit(const pneu_model *m, int i) {
  return i >= 0 && i < m->c.L.n ? m->c.state_unit[i] : NULL;
}
double pneu_model_state_nominal(const pneu_model *m, int i) {
  return i >= 0 && i < m->c.L.n ? m->c.scale[i] : 0.0;
}
int pneu_model_indicator_count(const pneu_model *m) { return m->c.nroots; }
const char *pneu_model_indicator_name(const pneu_model *m, int i) {
  return i >= 0 && i < m->c.nroots ? m->ind_name[i] : NULL;
}

void pneu_model_initial(pneu_model *m, double *y) {
  pneu_circuit_body_mut(&m->c)->F_ext = m->in[PNEU_INPUT_F_EXT];
  pneu_circuit_initial(&m->c, y);
  if (m->external) {
    apply_commands(m);
    pneu_event scratch[PNEU_MAX_EVENTS_PER_STEP];
    (void)pneu_circuit_settle(&m->c, 0.0, y, scratch, 0);
  }
}

pneu_status pneu_model_derivatives(const pneu_model *m, double t, const double *y, double *ydot) {
  pneu_circuit_rhs(&m->c, t, y, ydot);
  for (int i = 0; i < m->c.L.n; ++i)
    if (!isfinite(ydot[i])) return PNEU_ESOLVER;
  return PNEU_OK;
}

void pneu_model_jacobian(const pneu_model *m, double t, const double *y, double *J) {
  pneu_circuit_jacobian(&m->c, t, y, J);
}

void pneu_model_indicators(const pneu_model *m, double t, const double *y, double *g) {
  pneu_circuit_roots(&m->c, t, y, g);
}

int pneu_model_event_update(pneu_model *m, double t, double *y, const double *g_before,
                            int *y_changed, pneu_event *events, int max) {
  pneu_circuit *c = &m->c;
  int found[PNEU_MAX_ROOTS] = {0};
  if (g_before) {
    double g[PNEU_MAX_ROOTS];
    pneu_circuit_roots(c, t, y, g);
    for (int i = 0; i < c->nroots; ++i) {
      if (g_before[i] < 0 && g[i] >= 0)
        found[i] = 1;
      else if (g_before[i] > 0 && g[i] <= 0)
        found[i] = -1;
    }
  }
  apply_commands(m);
  double y0[PNEU_MAX_STATES];
  memcpy(y0, y, sizeof(double) * (size_t)c->L.n);
  pneu_event ev[PNEU_MAX_EVENTS_PER_STEP];
  const int n = pneu_circuit_handle(c, t, y, found, ev);
  if (y_changed) *y_changed = memcmp(y0, y, sizeof(double) * (size_t)c->L.n) != 0;
  if (events)
    for (int i = 0; i < n && i < max; ++i) events[i] = ev[i];
  return n;
}

int pneu_model_columns(const pneu_model *m, pneu_column_info *out, int max) {
  int n = 0;
  for (; n < m->ncols && n < max; ++n) out[n] = m->cols[n];
  return n;
}

void pneu_model_outputs(const pneu_model *m, double t, const double *y, double *row) {
  pneu_circuit_output(&m->c, t, y, row);
}

pneu_status pneu_model_set_input(pneu_model *m, pneu_model_input in, double value) {
  if ((unsigned)in >= PNEU_INPUT_COUNT || !isfinite(value)) return PNEU_EINVAL;
  if (in != PNEU_INPUT_F_EXT) value = value != 0.0;
  m->in[in] = value;
  if (in == PNEU_INPUT_F_EXT) pneu_circuit_body_mut(&m->c)->F_ext = value;
  return PNEU_OK;
}

double pneu_model_get_input(const pneu_model *m, pneu_model_input in) {
  return (unsigned)in < PNEU_INPUT_COUNT ? m->in[in] : NAN;
}

int pneu_model_input_used(const pneu_model *m, pneu_model_input in) {
  return in == PNEU_INPUT_F_EXT || ((unsigned)in < PNEU_INPUT_COUNT && (m->used & (1u << in)));
}

void pneu_model_set_external(pneu_model *m, int on) { m->external = on != 0; }
int pneu_model_external(const pneu_model *m) { return m->external; }

pneu_model_modes pneu_model_get_modes(const pneu_model *m) {
  return (pneu_model_modes){.phase = m->c.m.plc.phase, .carriage = m->c.m.body[0],
                            .brake_engaged = m->c.m.alpha[0], .stopped = m->c.m.stopped};
}

/* A snapshot: what pneu_model_set_params keeps or replaces, plus the inputs. The circuit's
 * other fields are derived from the parameters by pneu_circuit_init (the same for the same
 * parameters), the names and the variables from the layout, which a restore keeps. */
struct pneu_model_snapshot {
  pneu_params p;
  pneu_modes modes;
  double in[PNEU_INPUT_COUNT];
  int external;
};

pneu_model_snapshot *pneu_model_snapshot_take(const pneu_model *m) {
  pneu_model_snapshot *s = m ? malloc(sizeof *s) : NULL;
  if (s) pneu_model_snapshot_update(s, m);
  return s;
}

void pneu_model_snapshot_update(pneu_model_snapshot *s, const pneu_model *m) {
  if (!s || !m) return;
  s->p = m->p;
  s->modes = m->c.m;
  memcpy(s->in, m->in, sizeof s->in);
  s->external = m->external;
}

pneu_status pneu_model_snapshot_restore(pneu_model *m, const pneu_model_snapshot *s,
                                        pneu_error *err) {
  if (!m || !s) return pneu_error_set(err, PNEU_EINVAL, "model: no model or no snapshot");
  if (!same_layout(&m->p, &s->p))
    return pneu_error_set(err, PNEU_ECONSIST,
                          "model: the snapshot is of a model with another level, brake type, "
                          "thermal model or netlist");
  if (!same_params(&s->p, &m->p)) {
    pneu_circuit_init(&m->c, &s->p); /* the derived constants of s's parameters, as they were */
    m->p = s->p;
  }
  m->c.m = s->modes;
  memcpy(m->in, s->in, sizeof m->in);
  m->external = s->external;
  pneu_circuit_body_mut(&m->c)->F_ext = m->in[PNEU_INPUT_F_EXT];
  return PNEU_OK;
}

void pneu_model_snapshot_free(pneu_model_snapshot *s) { free(s); }

int pneu_model_var_count(const pneu_model *m) { return m->nvars; }
const pneu_model_var *pneu_model_var_at(const pneu_model *m, int i) {
  return i >= 0 && i < m->nvars ? &m->var[i] : NULL;
}
const pneu_model_var *pneu_model_var_find(const pneu_model *m, unsigned vr) {
  for (int i = 0; i < m->nvars; ++i)
    if (m->var[i].vr == vr) return &m->var[i];
  return NULL;
}
const pneu_param_info *pneu_model_var_param(const pneu_model *m, const pneu_model_var *v) {
  return m && v && v->kind == PNEU_VARK_PARAM && v->index >= 0 && v->index < m->nparams
             ? &m->param[v->index]
             : NULL;
}

int pneu_model_var_index(const pneu_model *m, const pneu_model_var *v) {
  return v >= m->var && v < m->var + m->nvars ? (int)(v - m->var) : -1;
}

double pneu_model_var_value(const pneu_model *m, const pneu_model_var *v, double t,
                            const double *y) {
  double buf[PNEU_COL_MAX + PNEU_MAX_ROOTS + PNEU_MAX_STATES];
  switch (v->kind) {
    case PNEU_VARK_TIME: return t;
    case PNEU_VARK_PARAM: return param_value(&m->p, &m->param[v->index]);
    case PNEU_VARK_EXTERNAL: return m->external;
    case PNEU_VARK_INPUT: return m->in[v->index];
    case PNEU_VARK_OUTPUT:
      pneu_circuit_output(&m->c, t, y, buf);
      return buf[v->index];
    case PNEU_VARK_STATE: return y[v->index];
    case PNEU_VARK_DERIVATIVE:
      pneu_circuit_rhs(&m->c, t, y, buf);
      return buf[v->index];
    case PNEU_VARK_INDICATOR:
      pneu_circuit_roots(&m->c, t, y, buf);
      return buf[v->index];
    case PNEU_VARK_BRAKE_ENGAGED: return m->c.m.alpha[0];
    case PNEU_VARK_STOPPED: return m->c.m.stopped;
    case PNEU_VARK_SENSOR: { /* the PLC's inputs: the ДД's readings */
      double dd[2];
      pneu_circuit_dd(&m->c, y, dd);
      return dd[v->index != 0];
    }
  }
  return NAN;
}
