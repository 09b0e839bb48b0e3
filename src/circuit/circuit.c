/*
 * The drive: assembly of chambers, restrictions, carriage, brake, jet sensor, spools and PLC into
 * one hybrid system (article eqs. 1-20; see circuit.h and docs/model.md).
 *
 *  carriage, eq. (1):  m·dv/dt = S(P1 - P2) - F_вн - k_вт·v - F_тр·sign(v) - α·F_т (+ end stops)
 *                       with F_тр and α·F_т as friction (stick/slip, src/mech/body.c)
 *  chambers, eqs. (10)-(13):  dp/dt = k·R·T·G/W - k·p·(dW/dt)/W,
 *                       W1 = S(x + x01), W2 = S(L - x + x02), T = T_м (p/p_м)^((k-1)/k)
 *  jet sensor, eqs. (14)-(15):  P3 fed from P1 through f3, exhausted through nozzle f4(x);
 *                       P4 fed through f5, exhausted through f6(x)
 *  control channel, eq. (16):  P5 filled from supply / vented by Р3
 *  brake, eqs. (2)-(3) or listing:  F_т = μ·N (spring-applied, N the pad's normal force) or
 *                       F_т = k_т·(P5 - p_a)·S_т (pressure-applied)
 *  spools, eqs. (17)-(20) (circuit level): m ẍ = F_drive - preload - c·x - F_c·sign(ẋ) - k ẋ,
 *                       rigid stops at 0 and the stroke; openings u = x/stroke
 * Gas flowing in from the atmosphere is taken at T_м (ambient = supply temperature).
 */
#include "circuit/circuit.h"
#include "circuit/parts.h"
#include "circuit/signals.h"
#include "circuit/types.h"

#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <string.h>

#include "pneudrive/gas.h"


static pneu_body body_of_spool(const pneu_spool_params *s) {
  return (pneu_body){.mass = s->mass, .k_visc = s->k_visc, .F_coulomb = s->F_coulomb,
                     .F_static = s->F_coulomb, .x_lo = 0.0, .x_hi = s->stroke, .rigid = 1};
}

static const pneu_spool_params *spool_params(const pneu_circuit *c, int i) {
  return (const pneu_spool_params *)(const void *)((const char *)&c->p +
                                                   c->spool_def[i].params_off);
}

_Static_assert(PNEU_COL_XS1 + PNEU_STD_SPOOLS - 1 == PNEU_COL_XS4,
               "a standard column per spool, consecutive");

_Static_assert(2 + 2 * PNEU_NET_MAX_CHAMBERS + 2 * PNEU_MAX_SPOOLS + 2 <= PNEU_MAX_STATES,
               "the largest layout must fit");

static int add_state(pneu_circuit *c, const char *name, const char *unit, double scale) {
  int i = c->L.n++;
  c->state_name[i] = name;
  c->state_unit[i] = unit;
  c->scale[i] = scale;
  return i;
}

int pneu_circuit_add_state(pneu_circuit *c, const char *name, const char *unit, double scale) {
  return add_state(c, name, unit, scale);
}

/* The name of the chamber of role r ("" if none: no state, no node). */
static const char *role_name(const pneu_circuit *c, pneu_role r) {
  const int i = pneu_role_chamber(&c->p, &c->p.netlist, r);
  return i >= 0 ? c->p.netlist.c[i].name : "";
}

/* The pressure state's name of chamber i of the netlist into sn (size n): a role's chamber the
 * name of the role's standard column without its unit (p1 ... p5, py: the same FMI variables
 * whatever the chamber is called), any other "p" and its name in lower case. */
static void chamber_state_name(const pneu_circuit *c, int i, char *sn, size_t n) {
  static const int column[PNEU_ROLE_COUNT] = {
      [PNEU_ROLE_SIDE1] = PNEU_COL_P1,   [PNEU_ROLE_SIDE2] = PNEU_COL_P2,
      [PNEU_ROLE_BRAKE] = PNEU_COL_P5,   [PNEU_ROLE_SENSOR1] = PNEU_COL_P3,
      [PNEU_ROLE_SENSOR2] = PNEU_COL_P4, [PNEU_ROLE_PILOT] = PNEU_COL_PY};
  for (int r = 0; r < PNEU_ROLE_COUNT; ++r)
    if (pneu_role_chamber(&c->p, &c->p.netlist, (pneu_role)r) == i) {
      const char *col = pneu_column_name(column[r]); /* "p1_Pa" */
      const char *unit = strrchr(col, '_');
      snprintf(sn, n, "%.*s", (int)(unit ? unit - col : (ptrdiff_t)strlen(col)), col);
      return;
    }
  snprintf(sn, n, "p%s", c->p.netlist.c[i].name);
  for (char *q = sn; *q; ++q)
    if (*q >= 'A' && *q <= 'Z') *q = (char)(*q - 'A' + 'a');
}

int pneu_circuit_pressure_state(const pneu_circuit *c, const char *name) {
  for (int i = 0; i < PNEU_NET_MAX_CHAMBERS; ++i)
    if (c->state_buf[i][0][0] && strcmp(c->state_buf[i][1], name) == 0) return c->state_ip[i];
  return -1;
}

void pneu_circuit_init(pneu_circuit *c, const pneu_params *p) {
  memset(c, 0, sizeof *c);
  c->p = *p;
  p = &c->p;
  const double pm = p->gas.p_supply;
  pneu_layout *L = &c->L;
  L->xt = L->vt = L->u = -1;
  for (int i = 0; i < PNEU_MAX_BRAKES; ++i) L->tx[i] = L->tv[i] = -1;
  for (int i = 0; i < PNEU_MAX_SPOOLS; ++i) L->xs[i] = L->vs[i] = -1;
  for (int i = 0; i < PNEU_MAX_BODIES; ++i) L->bx[i] = L->bv[i] = -1;
  /* position and speed scales a tenth of the stroke and of 1 m/s: the positioning stage moves
   * at a few cm/s and its accuracy is sub-millimetre (bench: accuracy vs SciPy LSODA) */
  L->x = add_state(c, "x", "m", 0.1 * p->cylinder.stroke); /* the first body's, leading */
  L->v = add_state(c, "v", "m/s", 0.1);
  /* the chambers' pressures, in the order of the netlist; the reference netlist is kept in the
   * circuit's parameters so that every name lives as long as the circuit */
  if (c->p.netlist.n == 0 && pneu_strategy_proportional(p->control.strategy))
    pneu_netlist_reference_prop(&c->p.netlist);
  else if (c->p.netlist.n == 0)
    pneu_netlist_reference(p->control.level, &c->p.netlist);
  (void)pneu_netlist_compat(&c->p.netlist); /* a netlist built in C: reservoir.c's rule */
  int nch = 0;
  for (int i = 0; i < c->p.netlist.n && nch < PNEU_NET_MAX_CHAMBERS; ++i) {
    const pneu_component_def *cd = &c->p.netlist.c[i];
    if (pneu_comp_kind_of(cd->type) != PNEU_COMP_CHAMBER) continue;
    char *sn = c->state_buf[nch][0];
    chamber_state_name(c, i, sn, sizeof c->state_buf[0][0]);
    snprintf(c->state_buf[nch][1], sizeof c->state_buf[0][1], "%s", cd->name);
    c->state_ip[nch++] = add_state(c, sn, "Pa", pm);
  }
  pneu_line_states(c); /* the lines' cells and faces (line.c) */
  /* the chambers of the roles (their volume laws, not their names): the standard columns, the
   * initial state; the ДД's inputs: the chambers its ports name (pressuresensor.c) */
  for (int r = 0; r < PNEU_ROLE_COUNT; ++r)
    c->role_ip[r] = pneu_circuit_pressure_state(c, role_name(c, (pneu_role)r));
  const char *dd[2];
  (void)pneu_pressure_sensor_inputs(&c->p, &c->p.netlist, dd);
  for (int k = 0; k < 2; ++k) c->dd_ip[k] = pneu_circuit_pressure_state(c, dd[k]);
  /* the bodies and the brake: netlist components, or joined as in the reference netlists (the
   * carriage between chambers 1 and 2 with the group carriage.*, the brake on the brake
   * channel) when the netlist has none */
  c->body[0] = (pneu_cbody){.name = "carriage",
                            .off = offsetof(pneu_params, carriage),
                            .face_ip = {c->role_ip[PNEU_ROLE_SIDE1], c->role_ip[PNEU_ROLE_SIDE2]}};
  c->brake[0] = (pneu_cbrake){.name = "brake", .off = offsetof(pneu_params, brake),
                              .ip = c->role_ip[PNEU_ROLE_BRAKE]};
  int nbodies = 0, nbrakes = 0;
  for (int i = 0; i < c->p.netlist.n; ++i) {
    const pneu_component_def *cd = &c->p.netlist.c[i];
    const pneu_comp_type *t = pneu_comp_type_find(cd->type);
    const int kind = t ? (int)t->kind : -1;
    if (kind == PNEU_COMP_BODY && nbodies < PNEU_MAX_BODIES) {
      pneu_cbody *b = &c->body[nbodies++];
      b->name = cd->name;
      if (!pneu_comp_params_offset(t, &c->p.netlist, i, &b->off)) /* checked by validation */
        b->off = offsetof(pneu_params, carriage);
      b->face_ip[0] = pneu_circuit_pressure_state(c, cd->a);
      b->face_ip[1] = pneu_circuit_pressure_state(c, cd->b);
    } else if (kind == PNEU_COMP_BRAKE && nbrakes < PNEU_MAX_BRAKES) {
      /* it reads its parameters where they are: its own, else its group brake.* (brake.c) */
      pneu_cbrake *br = &c->brake[nbrakes++];
      br->name = cd->name;
      if (!pneu_comp_params_offset(t, &c->p.netlist, i, &br->off)) /* checked by validation */
        br->off = offsetof(pneu_params, brake);
      br->ip = pneu_circuit_pressure_state(c, cd->a);
      br->body = 0;
      for (int j = 0, nb = 0; j < c->p.netlist.n; ++j) /* its pad holds the body its port b names */
        if (pneu_comp_kind_of(c->p.netlist.c[j].type) == PNEU_COMP_BODY) {
          if (strcmp(c->p.netlist.c[j].name, cd->b) == 0 && nb < PNEU_MAX_BODIES) br->body = nb;
          ++nb;
        }
    }
  }
  c->nbrakes = nbrakes > 0 ? nbrakes : 1;
  for (int k = 0; k < c->nbrakes; ++k) {
    pneu_cbrake *br = &c->brake[k];
    const pneu_brake_params *bq = pneu_circuit_brakep(c, k);
    br->who = k == 0 ? "brake" : br->name; /* the article's word for the first */
    br->ix = br->iv = -1;
    br->St = PNEU_PI * bq->bore * bq->bore / 4;
    br->piston = (pneu_body){.mass = bq->piston_mass, .k_visc = bq->k_visc, .F_coulomb = 0,
                             .F_static = 0, .x_lo = 0, .x_hi = bq->gap, .rigid = 1};
  }
  c->ctl = pneu_netlist_ctl_body(&c->p.netlist); /* its port a names it, else the first */
  if (c->ctl >= (nbodies > 0 ? nbodies : 1)) c->ctl = 0;
  /* the spools the netlist's parts declare (spools.c; none at the program level) */
  c->nspools = pneu_spools_list(p, &c->p.netlist, c->spool_def, c->spool_names, PNEU_MAX_SPOOLS);
  if (c->nspools > PNEU_MAX_SPOOLS) c->nspools = PNEU_MAX_SPOOLS; /* the check bounds them */
  for (int k = 0; k < PNEU_STD_SPOOLS; ++k) c->col_spool[k] = -1;
  for (int i = 0; i < c->nspools; ++i) {
    const pneu_spool_params *s = spool_params(c, i);
    L->xs[i] = add_state(c, c->spool_def[i].xs, "m", s->stroke);
    L->vs[i] = add_state(c, c->spool_def[i].vs, "m/s", 1.0);
    c->spool[i] = body_of_spool(s);
    if (c->spool_def[i].column >= 0) c->col_spool[c->spool_def[i].column - PNEU_COL_XS1] = i;
  }
  if (pneu_circuit_brake(c)->type == PNEU_BRAKE_SPRING) { /* the first brake's piston: xt, vt */
    snprintf(c->brake[0].xs, sizeof c->brake[0].xs, "xt");
    snprintf(c->brake[0].vs, sizeof c->brake[0].vs, "vt");
    L->xt = L->tx[0] = c->brake[0].ix = add_state(c, "xt", "m", pneu_circuit_brake(c)->gap);
    L->vt = L->tv[0] = c->brake[0].iv = add_state(c, "vt", "m/s", 1.0);
  }
  if (pneu_strategy_proportional(p->control.strategy)) L->u = add_state(c, "u", "1", 1.0);
  c->nbodies = nbodies > 0 ? nbodies : 1;
  for (int k = 0; k < c->nbodies; ++k) { /* each body: eq. (1), its states, its cylinder */
    pneu_cbody *b = &c->body[k];
    const pneu_carriage_params *bq = pneu_circuit_bodyp(c, k);
    b->who = k == 0 ? "carriage" : b->name; /* the article's word for the first */
    if (k == 0) { /* the first body's states lead the vector: x, v */
      snprintf(b->xs, sizeof b->xs, "x");
      snprintf(b->vs, sizeof b->vs, "v");
      b->ix = L->x;
      b->iv = L->v;
    } else { /* the others' after the spools, the brake piston and u: x_NAME, v_NAME */
      snprintf(b->xs, sizeof b->xs, "x_%s", b->name);
      snprintf(b->vs, sizeof b->vs, "v_%s", b->name);
      b->ix = add_state(c, b->xs, "m", 0.1 * p->cylinder.stroke);
      b->iv = add_state(c, b->vs, "m/s", 0.1);
    }
    L->bx[k] = b->ix;
    L->bv[k] = b->iv;
    b->body = (pneu_body){.mass = bq->mass, .k_visc = bq->k_visc, .F_coulomb = bq->F_coulomb,
                          .F_static = bq->F_static, .rigid = 0};
    const pneu_body_cyl cyl = pneu_body_cylinder(p, &c->p.netlist, k); /* its own, or cylinder.* */
    b->S = cyl.Sa;
    b->Sb = cyl.Sb;
    b->stroke = cyl.stroke;
  }
  for (int k = 1; k < c->nbrakes; ++k) { /* the other brakes' pistons, last: xt_NAME, vt_NAME */
    pneu_cbrake *br = &c->brake[k];
    if (pneu_circuit_brakep(c, k)->type != PNEU_BRAKE_SPRING) continue;
    snprintf(br->xs, sizeof br->xs, "xt_%s", br->name);
    snprintf(br->vs, sizeof br->vs, "vt_%s", br->name);
    L->tx[k] = br->ix = add_state(c, br->xs, "m", pneu_circuit_brakep(c, k)->gap);
    L->tv[k] = br->iv = add_state(c, br->vs, "m/s", 1.0);
  }
  /* the drive's ambient: its atmosphere's pressure (gas.p_atm if the netlist has none) */
  const int amb = pneu_netlist_ambient(&c->p.netlist);
  c->p_amb = amb >= 0 ? pneu_reservoir_of(&c->p, &c->p.netlist.c[amb]).p : p->gas.p_atm;
  c->T_atm_ad = pneu_gas_temperature(&p->gas, c->p_amb);
  pneu_net_build(c);
  pneu_valve_timing_init(c); /* the on/off valves' openings as states, if timed */
  pneu_dirvalve_init(c);     /* the directional valves' spools (dirvalve_switch.c) */
  pneu_lift_init(c);         /* the regulators' and quick exhausts' paths (lift.c) */
  /* datasheet nominal flows set the ISO 6358 conductances: of every flow law of every edge
   * (each type's ops name its parts; a group two edges share is set twice, to the same C) */
  for (int k = 0; k < c->net.nedges; ++k) {
    const pneu_edge *ed = &c->net.edge[k];
    for (int j = 0; j < ed->ops->nparts; ++j) {
      pneu_restriction *r =
          (pneu_restriction *)(void *)((char *)&c->p + ed->restriction_off + ed->ops->part[j]);
      if (r->qn > 0) r->C = pneu_iso_conductance(r->qn, r->b);
    }
  }
  c->node_p1 = pneu_net_find_node(&c->net, role_name(c, PNEU_ROLE_SIDE1));
  c->node_p2 = pneu_net_find_node(&c->net, role_name(c, PNEU_ROLE_SIDE2));
  for (int k = 0; k < c->net.nedges; ++k) { /* the flows of the columns G1 and G2 */
    pneu_edge *ed = &c->net.edge[k];
    const pneu_node *na = &c->net.node[ed->a], *nb = &c->net.node[ed->b];
    /* G1 is the net flow into chamber 1 from the reservoirs, G2 the net flow out of chamber 2
     * to them: an edge counts with its sign, -column where it subtracts (the proportional Р2's
     * A -> T out of chamber 1 and P -> B into chamber 2, counter-pressure braking) */
    const int res_a = na->kind == PNEU_NODE_RESERVOIR, res_b = nb->kind == PNEU_NODE_RESERVOIR;
    ed->column = ed->b == c->node_p1 && res_a   ? PNEU_COL_G1
                 : ed->a == c->node_p1 && res_b ? -PNEU_COL_G1
                 : ed->a == c->node_p2 && res_b ? PNEU_COL_G2
                 : ed->b == c->node_p2 && res_a ? -PNEU_COL_G2
                                                : 0;
    if (ed->ops->flow_is_state) /* a line's face at chamber 1 or 2 carries G1, G2 (line.c) */
      ed->column = ed->b == c->node_p1   ? PNEU_COL_G1
                   : ed->a == c->node_p1 ? -PNEU_COL_G1
                   : ed->a == c->node_p2 ? PNEU_COL_G2
                   : ed->b == c->node_p2 ? -PNEU_COL_G2
                                         : 0;
    if (ed->column) c->col_edge[c->ncol_edges++] = k;
  }
  if (p->gas.thermal == PNEU_THERMAL_ENERGY) { /* temperatures are states, after all others */
    for (int i = 0, k = 0; i < c->net.nnodes; ++i) {
      pneu_node *nd = &c->net.node[i];
      if (nd->kind != PNEU_NODE_CHAMBER) continue;
      char tmp[sizeof c->state_buf[0][2] + 2], *tn = c->state_buf[k][2]; /* "T1" for p1, "Ty" for py */
      snprintf(tmp, sizeof tmp, "T%s", c->state_buf[k][0] + 1);
      memcpy(tn, tmp, sizeof c->state_buf[0][2] - 1);
      tn[sizeof c->state_buf[0][2] - 1] = '\0';
      nd->iT = add_state(c, tn, "K", p->gas.T_supply);
      ++k;
    }
  }
  /* trace columns: a chamber that feeds no standard column (the roles') gets its own */
  c->ncols = PNEU_COL_COUNT;
  for (int i = 0; i < c->net.nnodes; ++i) {
    const pneu_node *nd = &c->net.node[i];
    if (nd->kind != PNEU_NODE_CHAMBER) continue;
    int std = 0;
    for (int r = 0; r < PNEU_ROLE_COUNT; ++r) std |= nd->ch.ip == c->role_ip[r];
    if (std) continue;
    for (int temp = 0; temp < 1 + (nd->iT >= 0) && c->nextra < PNEU_CIRCUIT_MAX_EXTRA; ++temp) {
      c->extra_node[c->nextra] = i;
      c->extra_temp[c->nextra++] = temp;
    }
  }
  /* each body but the first (x_m, v_m_s): its position and speed */
  for (int k = 1; k < c->nbodies; ++k)
    for (int w = 0; w < 2 && c->nextra < PNEU_CIRCUIT_MAX_EXTRA; ++w) {
      c->extra_node[c->nextra] = k;
      c->extra_temp[c->nextra++] = w ? PNEU_EXTRA_BODY_V : PNEU_EXTRA_BODY_X;
    }
  /* each brake but the first (F_brake_N, xt_m): its force and its piston's position */
  for (int k = 1; k < c->nbrakes; ++k)
    for (int w = 0; w < 1 + (c->brake[k].ix >= 0) && c->nextra < PNEU_CIRCUIT_MAX_EXTRA; ++w) {
      c->extra_node[c->nextra] = k;
      c->extra_temp[c->nextra++] = w ? PNEU_EXTRA_BRAKE_XT : PNEU_EXTRA_BRAKE_F;
    }
  /* and each edge whose type asks for it: its flow (registry: pneu_edge_ops.flow_column) */
  for (int k = 0; k < c->net.nedges && c->nextra < PNEU_CIRCUIT_MAX_EXTRA; ++k)
    if (c->net.edge[k].ops && c->net.edge[k].ops->flow_column) {
      c->extra_node[c->nextra] = k;
      c->extra_temp[c->nextra++] = PNEU_EXTRA_FLOW;
    }
  /* and each spool without a standard column (a second distributor's): its position */
  for (int i = 0; i < c->nspools && c->nextra < PNEU_CIRCUIT_MAX_EXTRA; ++i)
    if (c->spool_def[i].column < 0) {
      c->extra_node[c->nextra] = i;
      c->extra_temp[c->nextra++] = PNEU_EXTRA_SPOOL;
    }
  /* and each directional valve: its spool position (dirvalve.h) */
  for (int i = 0; i < c->ndirvalves && c->nextra < PNEU_CIRCUIT_MAX_EXTRA; ++i) {
    c->extra_node[c->nextra] = i;
    c->extra_temp[c->nextra++] = PNEU_EXTRA_VALVE;
  }
  c->ncols = PNEU_COL_COUNT + c->nextra;
  /* Event indicators: the first body's (stick/slip 2, end stops 2), PLC, then α or the piston,
   * then the spools, ..., the other bodies' last. */
  int n = 0;
  c->body[0].root = n;
  n += PNEU_BODY_NROOTS;
  c->body[0].root_stop = n;
  n += PNEU_CONTACT_NROOTS;
  c->root_plc = n;
  n += PNEU_PLC_NROOTS;
  c->root_spool = c->root_prop = -1;
  c->brake[0].root = n; /* the first brake's: α or its piston's */
  n += c->brake[0].ix >= 0 ? PNEU_BODY_NROOTS : PNEU_ALPHA_NROOTS;
  if (c->nspools > 0) { /* one body each */
    c->root_spool = n;
    n += PNEU_BODY_NROOTS * c->nspools;
  }
  for (int i = 0; i < c->nspools; ++i) /* the nodes on the pressure-driven spools' faces */
    for (int f = 0; f < 2; ++f) {
      const char *face = c->spool_def[i].face[f];
      const int pressure = c->spool_def[i].drive == PNEU_SPOOL_PRESSURE;
      c->spool_face[i][f] = !pressure ? -1
                            : !face   ? c->node_amb /* the atmosphere */
                                      : pneu_net_find_node(&c->net, face);
    }
  if (L->u >= 0) {
    c->root_prop = n;
    n += PNEU_PROP_NROOTS;
  }
  c->root_valve = c->nvalves > 0 ? n : -1;
  n += PNEU_VALVE_NROOTS * c->nvalves;
  for (int k = 0; k < c->net.nedges; ++k) { /* switched edges: check valves */
    c->root_edge[k] = c->net.edge[k].ops->indicator ? n++ : -1;
    if (c->root_edge[k] >= 0) c->switched[c->nswitched++] = k;
  }
  for (int k = 1; k < c->nbodies; ++k) { /* the other bodies, last */
    c->body[k].root = n;
    c->body[k].root_stop = n + PNEU_BODY_NROOTS;
    n += PNEU_XBODY_NROOTS;
  }
  for (int k = 1; k < c->nbrakes; ++k) { /* and the other brakes */
    c->brake[k].root = n;
    n += c->brake[k].ix >= 0 ? PNEU_BODY_NROOTS : PNEU_ALPHA_NROOTS;
  }
  n = pneu_dirvalve_alloc_roots(c, n); /* the directional valves, after them */
  n = pneu_lift_alloc_roots(c, n);     /* the pressure-switched paths, last */
  n = pneu_signals_build(c, n); /* the signal sources' (signals.h), last */
  c->nroots = n;
  for (int i = 0; i < c->sig.n && c->nextra < PNEU_CIRCUIT_MAX_EXTRA; ++i) { /* their columns */
    c->extra_node[c->nextra] = i;
    c->extra_temp[c->nextra++] = PNEU_EXTRA_SIGNAL;
  }
  c->ncols = PNEU_COL_COUNT + c->nextra;
}

static pneu_opening opening_const(double u) {
  return (pneu_opening){.u = u, .j = {-1, -1}, .d = {0.0, 0.0}};
}

/* One factor s (or 1 - s) of an opening: its value, and its gradient into o->j, o->d only if
 * grad (a constant at every call, so each caller gets its own copy without the gradient's
 * work when it needs none: the right-hand side). */
static inline double factor_eval(const pneu_circuit *c, const double *y, const pneu_factor *f,
                                 const int grad, pneu_opening *o) {
  double u;
  if (grad) {
    o->j[1] = -1;
    o->d[1] = 0.0;
  }
  switch (f->kind) {
    case PNEU_SIG_PLC:
      if (f->ix >= 0) { /* a timed valve: its opening state (valvetiming.c) */
        u = y[f->ix];
        if (grad) {
          o->j[0] = f->ix;
          o->d[0] = 1.0;
        }
        break;
      }
      u = *(const int *)(const void *)((const char *)&c->m.plc + f->plc_off);
      if (grad) {
        o->j[0] = -1;
        o->d[0] = 0.0;
      }
      break;
    case PNEU_SIG_SIGNAL: { /* a named signal, constant between events (signals.h) */
      const double s = c->m.sig.value[f->arg];
      u = s < 0.0 ? 0.0 : s > 1.0 ? 1.0 : s;
      if (grad) {
        o->j[0] = -1;
        o->d[0] = 0.0;
      }
      break;
    }
    case PNEU_SIG_PROP: { /* a port of the proportional Р2: a(±u), propvalve.c */
      double da;
      const double s = f->invert ? -y[f->arg] : y[f->arg];
      u = pneu_prop_opening(s, f->scale, &da);
      if (grad) {
        o->j[0] = f->arg;
        o->d[0] = f->invert ? -da : da;
      }
      return u; /* invert chose the side, not 1 - u */
    }
    case PNEU_SIG_VALVE: { /* a directional valve's path (dirvalve.c): s, or a 5/3's side */
      const int on = f->scale == 0.0 || c->m.dv[f->arg].side == (f->scale > 0 ? 1 : -1);
      const double sg = f->scale < 0 ? -1.0 : 1.0;
      u = on ? sg * y[f->ix] : 0.0;
      if (grad) {
        o->j[0] = on ? f->ix : -1;
        o->d[0] = on ? sg : 0.0;
      }
      break;
    }
    case PNEU_SIG_LIFT: { /* a pressure-switched path (lift.c): g/(g + w) while open */
      const pneu_lift *l = &c->lift[f->arg];
      u = 0.0;
      double du = 0.0;
      if (c->m.lift.open[f->arg]) {
        const double g = pneu_lift_g(c, f->arg, y), s = g + l->w;
        u = g / s;
        du = l->sg * l->w / (s * s);
      }
      if (grad) { /* the one factor of its port: both its pressures */
        const int jx = l->x >= 0 && c->net.node[l->x].kind == PNEU_NODE_CHAMBER
                           ? c->net.node[l->x].ch.ip : -1;
        const int jy = l->y >= 0 && c->net.node[l->y].kind == PNEU_NODE_CHAMBER
                           ? c->net.node[l->y].ch.ip : -1;
        o->j[0] = du != 0.0 ? jx : -1;
        o->d[0] = du;
        o->j[1] = du != 0.0 ? jy : -1;
        o->d[1] = -du;
      }
      return u;
    }
    case PNEU_SIG_SPOOL: /* u = x_s/stroke */
      u = y[f->arg] / f->scale;
      if (grad) {
        o->j[0] = f->arg;
        o->d[0] = 1.0 / f->scale;
      }
      break;
    case PNEU_SIG_TABLE: { /* area table t(x) over the nominal area A */
      const pneu_table *t = (const pneu_table *)(const void *)((const char *)&c->p + f->table_off);
      double slope;
      const double area = pneu_table_eval_d(t, y[f->ix], &slope);
      u = area / f->scale;
      if (grad) {
        o->j[0] = f->ix;
        o->d[0] = slope / f->scale;
      }
      break;
    }
    case PNEU_SIG_ONE:
    default:
      u = 1.0;
      if (grad) {
        o->j[0] = -1;
        o->d[0] = 0.0;
      }
      break;
  }
  if (f->invert) { /* 1 - u */
    u = 1.0 - u;
    if (grad) o->d[0] = -o->d[0];
  }
  return u;
}

/* The opening of a source into *o: 0, one factor, or the product of two (one state each); its
 * gradient (o->j, o->d) only if grad, else o->u alone. */
static inline void opening_eval(const pneu_circuit *c, const double *y,
                                const pneu_opening_src *src, const int grad, pneu_opening *o) {
  if (src->nf == 0) {
    if (grad)
      *o = opening_const(0.0);
    else
      o->u = 0.0;
    return;
  }
  const double ua = factor_eval(c, y, &src->f[0], grad, o);
  if (src->nf == 1) {
    o->u = ua;
    return;
  }
  pneu_opening b;
  const double ub = factor_eval(c, y, &src->f[1], grad, &b); /* product rule */
  o->u = ua * ub;
  if (grad) {
    o->j[1] = b.j[0];
    o->d[1] = ua * b.d[0];
    o->d[0] = ub * o->d[0];
  }
}

pneu_opening pneu_circuit_opening(const pneu_circuit *c, const double *y, int k) {
  pneu_opening o;
  opening_eval(c, y, &c->net.edge[k].open, 1, &o);
  return o;
}

/* The pressure of node i at y: a chamber's state or a reservoir's value. */
static inline double node_p(const pneu_circuit *c, const double *y, int i) {
  const pneu_node *nd = &c->net.node[i];
  return nd->kind == PNEU_NODE_CHAMBER ? y[nd->ch.ip] : nd->p;
}

/* The force without friction on body k at y, eq. (1): its faces' pressures on its piston area,
 * F_ext, the listing's end stops while in contact (at 0 and its stroke). */
static inline double body_force(const pneu_circuit *c, int k, const double *y) {
  const pneu_cbody *b = &c->body[k];
  const pneu_carriage_params *bq = pneu_circuit_bodyp(c, k);
  const double x = y[b->ix], v = y[b->iv];
  const int contact = c->m.contact[k];
  double F_stop = 0.0;
  if (contact < 0)
    F_stop = -bq->stop_stiffness * x - bq->stop_damping * v;
  else if (contact > 0)
    F_stop = -bq->stop_stiffness * (x - b->stroke) - bq->stop_damping * v;
  return pneu_cbody_pressure_force(b, y) - bq->F_ext + F_stop;
}

/* The mechanical part of pneu_circuit_eval: volumes, spool forces and openings, brake and
 * carriage forces; all the event indicators need (no temperatures, no flows). */
static void eval_mech(const pneu_circuit *c, const double *y, pneu_eval *e) {
  const pneu_layout *L = &c->L;
  const double pa = c->p_amb;

  /* spools (circuit level): drive forces, eqs. (17)-(20) */
  for (int i = 0; i < c->nspools; ++i) {
    const pneu_spool_def *sd = &c->spool_def[i];
    const pneu_spool_params *s = spool_params(c, i);
    double drive;
    if (sd->drive == PNEU_SPOOL_ELECTRIC) {
      const int on = *(const int *)(const void *)((const char *)&c->m.plc +
                                                  pneu_plc_output_offset(sd->command));
      drive = s->F_em * on;
    } else {
      drive = s->area * (node_p(c, y, c->spool_face[i][0]) - node_p(c, y, c->spool_face[i][1]));
    }
    e->F_spool[i] = drive - s->preload - s->spring * y[L->xs[i]];
  }
  /* the brakes, eqs. (2)-(3), each on its channel (P5 in the reference netlists) */
  for (int k = 0; k < c->nbrakes; ++k) {
    const pneu_cbrake *br = &c->brake[k];
    const pneu_brake_params *bp = pneu_circuit_brakep(c, k);
    const double p5 = y[br->ip];
    e->F_piston[k] = 0.0;
    e->F_brake[k] = 0.0;
    if (bp->type == PNEU_BRAKE_SPRING) {
      const double xt = y[br->ix]; /* the brake cylinders' volume is its channel's law */
      e->F_piston[k] = br->St * (p5 - pa) + bp->F_ext - bp->spring_rate * (bp->x0 - xt);
      if (c->m.piston[k] == PNEU_BODY_AT_LO)
        e->F_brake[k] = bp->mu * fmax(0.0, -e->F_piston[k]); /* pad normal force times μ */
    } else if (c->m.alpha[k]) {
      e->F_brake[k] = bp->k_t * fmax(0.0, p5 - pa) * br->St;
    }
  }

  /* the bodies' forces without friction, eq. (1), each with its own end stops */
  for (int k = 0; k < c->nbodies; ++k) e->F_body[k] = body_force(c, k, y);
}

/* Temperatures, volumes and mass flows (eqs. 9-16) over the network's one edge table; the
 * openings' gradients (for the Jacobian) only if grad. */
static inline void eval_gas(const pneu_circuit *c, const double *y, pneu_eval *e, const int grad) {
  const pneu_gas *gas = &c->p.gas;
  const pneu_net *n = &c->net;
  const double pa = c->p_amb, Ta = gas->T_supply;
  /* temperature-drop factors σ = (p/p_м)^((k-1)/(2k)) = sqrt(T/T_м) of the adiabatic chambers,
   * so the flows need no pow() of their own (pneu_flow_sigma); unknown (-1) otherwise */
  const int ad = gas->thermal == PNEU_THERMAL_ADIABATIC;
  for (int i = 0; i < n->nnodes; ++i) {
    const pneu_node *nd = &n->node[i];
    e->net[i] = 0.0;
    if (nd->kind == PNEU_NODE_RESERVOIR) {
      e->p[i] = nd->p;
      e->T[i] = nd->T;
      e->sig[i] = nd->sig;
      e->W[i] = e->dW[i] = 0.0;
      continue;
    }
    const double pi = y[nd->ch.ip];
    e->p[i] = pi;
    if (nd->iT >= 0) { /* energy balance: temperatures are states */
      e->T[i] = y[nd->iT];
      e->sig[i] = -1.0;
    } else if (!ad) { /* isothermal */
      e->T[i] = Ta;
      e->sig[i] = -1.0;
    } else { /* a vented chamber sits at exactly p_a: its temperature is cached */
      e->T[i] = pi == pa ? c->T_atm_ad : pneu_gas_temperature(gas, pi);
      e->sig[i] = sqrt(e->T[i] / Ta);
    }
    pneu_net_volume(&nd->ch, y, &e->W[i], &e->dW[i]);
  }
  /* mass flows, eqs. (12)-(16), summed into the net inflows in edge order */
  for (int k = 0; k < n->nedges; ++k) {
    const pneu_edge *ed = &n->edge[k];
    const int a = ed->a, b = ed->b;
    if (grad) /* a constant at each call: a copy of each, the gradient's work only in one */
      opening_eval(c, y, &ed->open, 1, &e->o[k]);
    else
      opening_eval(c, y, &ed->open, 0, &e->o[k]);
    /* the plain restriction called directly (the common case; shut: no flow), other types
     * through their operations */
    double G;
    if (ed->ops == &pneu_restriction_ops)
      G = e->o[k].u > 0.0 ? pneu_flow_sigma(pneu_net_restriction(&c->p, ed), gas, e->o[k].u,
                                            e->p[a], e->T[a], e->sig[a], e->p[b], e->T[b],
                                            e->sig[b])
                          : 0.0;
    else
      G = ed->ops->flow_is_state ? y[ed->face.iq] /* a line's face (line.c) */
                                 : ed->ops->flow(c, ed, k, e);
    e->G[k] = G;
    e->net[a] -= G;
    e->net[b] += G;
  }
}

void pneu_circuit_eval(const pneu_circuit *c, const double *y, pneu_eval *e) {
  eval_mech(c, y, e);
  eval_gas(c, y, e, 1);
}

void pneu_circuit_rhs(const pneu_circuit *c, double t, const double *y, double *ydot) {
  (void)t;
  const pneu_layout *L = &c->L;
  const pneu_gas *gas = &c->p.gas;
  const pneu_net *n = &c->net;
  pneu_eval e;
  eval_mech(c, y, &e);
  eval_gas(c, y, &e, 0); /* no opening gradients */
  for (int k = 0; k < c->nbodies; ++k) { /* the bodies, eq. (1) */
    const pneu_cbody *b = &c->body[k];
    const double vb = y[b->iv];
    ydot[b->ix] = pneu_body_is_held(c->m.body[k]) ? 0.0 : vb;
    ydot[b->iv] =
        pneu_body_accel(&b->body, c->m.body[k], vb, e.F_body[k], pneu_pad_force(c, &e, k));
  }
  if (gas->thermal == PNEU_THERMAL_ENERGY) {
    /* gas.thermal = energy: mass and energy balance of every chamber (pneu_chamber_energy),
     * each flow carrying the enthalpy of its upstream gas; the reservoirs at T_м */
    for (int i = 0; i < n->nnodes; ++i) e.H[i] = 0.0;
    for (int k = 0; k < n->nedges; ++k) {
      const int a = n->edge[k].a, b = n->edge[k].b;
      const double h = pneu_enthalpy_flow(e.G[k], e.T[a], e.T[b]);
      e.H[a] -= h;
      e.H[b] += h;
    }
    for (int i = 0; i < n->nnodes; ++i) {
      const pneu_node *nd = &n->node[i];
      if (nd->kind != PNEU_NODE_CHAMBER) continue;
      if (gas->h_wall > 0.0) /* heat exchange with the walls at T_м (src/gas/wall.c) */
        pneu_chamber_energy_wall(gas, e.p[i], e.T[i], e.W[i], e.dW[i], e.net[i], e.H[i],
                                 gas->h_wall * pneu_net_wall_area(&nd->ch, e.W[i]) *
                                     (gas->T_supply - e.T[i]),
                                 &ydot[nd->ch.ip], &ydot[nd->iT]);
      else
        pneu_chamber_energy(gas, e.p[i], e.T[i], e.W[i], e.dW[i], e.net[i], e.H[i],
                            &ydot[nd->ch.ip], &ydot[nd->iT]);
    }
  } else {
    for (int i = 0; i < n->nnodes; ++i) { /* eqs. (9)-(16) */
      const pneu_node *nd = &n->node[i];
      if (nd->kind != PNEU_NODE_CHAMBER) continue;
      ydot[nd->ch.ip] = pneu_chamber_dpdt_T(gas, e.p[i], e.T[i], e.W[i], e.dW[i], e.net[i]);
    }
  }
  for (int i = 0; i < c->nspools; ++i) {
    const double vs = y[L->vs[i]];
    ydot[L->xs[i]] = pneu_body_is_held(c->m.spool[i]) ? 0.0 : vs;
    ydot[L->vs[i]] = pneu_body_accel(&c->spool[i], c->m.spool[i], vs, e.F_spool[i], 0.0);
  }
  for (int k = 0; k < c->nbrakes; ++k) { /* the spring-applied brakes' pistons, eq. (3) */
    const pneu_cbrake *br = &c->brake[k];
    if (br->ix < 0) continue;
    const double vt = y[br->iv];
    ydot[br->ix] = pneu_body_is_held(c->m.piston[k]) ? 0.0 : vt;
    ydot[br->iv] = pneu_body_accel(&br->piston, c->m.piston[k], vt, e.F_piston[k], 0.0);
  }
  pneu_prop_rhs(c, ydot);
  pneu_valve_timing_rhs(c, y, ydot);
  pneu_dirvalve_rhs(c, y, ydot);
  pneu_line_rhs(c, y, &e, ydot); /* the lines' faces (line.c) */
}

static pneu_plc_inputs plc_inputs(const pneu_circuit *c, double t, const double *y) {
  double dd[2]; /* the ДД's (circuit level) */
  pneu_circuit_dd(c, y, dd);
  return (pneu_plc_inputs){.x = y[pneu_circuit_cx(c)], .dd_slow = dd[0], .dd_brake = dd[1],
                           .v = y[pneu_circuit_cv(c)], .t = t};
}

static double node_pressure(const pneu_circuit *c, const double *y, int i) {
  const pneu_node *nd = &c->net.node[i];
  return nd->kind == PNEU_NODE_CHAMBER ? y[nd->ch.ip] : nd->p;
}

static void roots_eval(const pneu_circuit *c, double t, const double *y, const pneu_eval *e,
                       double *g) {
  const pneu_layout *L = &c->L;
  for (int k = 0; k < c->nbodies; ++k) { /* a body: stick/slip, then its end stops */
    const pneu_cbody *b = &c->body[k];
    const double xk = y[b->ix];
    pneu_body_roots(&b->body, c->m.body[k], xk, y[b->iv], e->F_body[k], pneu_pad_force(c, e, k),
                    g + b->root);
    g[b->root_stop] = xk;                 /* low end stop */
    g[b->root_stop + 1] = b->stroke - xk; /* high end stop */
  }
  pneu_plc_inputs in = plc_inputs(c, t, y);
  pneu_plc_roots(&c->m.plc, &c->p.control, &in, g + c->root_plc);
  for (int k = 0; k < c->nbrakes; ++k) { /* α (pressure-applied) or the piston (spring) */
    const pneu_cbrake *br = &c->brake[k];
    if (br->ix < 0)
      g[br->root] = y[br->ip] - c->p_amb - pneu_circuit_brakep(c, k)->p_engage;
    else
      pneu_body_roots(&br->piston, c->m.piston[k], y[br->ix], y[br->iv], e->F_piston[k], 0.0,
                      g + br->root);
  }
  if (c->root_spool >= 0)
    for (int i = 0; i < c->nspools; ++i)
      pneu_body_roots(&c->spool[i], c->m.spool[i], y[L->xs[i]], y[L->vs[i]], e->F_spool[i], 0.0,
                      g + c->root_spool + PNEU_BODY_NROOTS * i);
  if (c->root_prop >= 0) pneu_prop_roots(c, t, y, g + c->root_prop);
  if (c->root_valve >= 0) pneu_valve_timing_roots(c, t, y, g + c->root_valve);
  pneu_dirvalve_roots(c, t, y, g);
  pneu_lift_roots(c, y, g);
  for (int j = 0; j < c->nswitched; ++j) { /* the switched edges (check valves) */
    const int k = c->switched[j];
    const pneu_edge *ed = &c->net.edge[k];
    g[c->root_edge[k]] = ed->ops->indicator(c, ed, node_pressure(c, y, ed->a),
                                            node_pressure(c, y, ed->b));
  }
  if (c->sig.nroots > 0) pneu_signals_roots(c, t, y, g);
}

void pneu_circuit_roots(const pneu_circuit *c, double t, const double *y, double *g) {
  pneu_eval e;
  eval_mech(c, y, &e); /* the indicators need forces and positions only */
  roots_eval(c, t, y, &e, g);
}

int pneu_circuit_push_event(pneu_event *ev, int n, double t, const double *y,
                            const pneu_circuit *c, pneu_event_kind kind, const char *what) {
  if (n >= PNEU_MAX_EVENTS_PER_STEP) return n;
  pneu_event *e = &ev[n];
  e->t = t;
  e->kind = kind;
  e->phase = c->m.plc.phase;
  e->x = y[pneu_circuit_cx(c)]; /* the controlled body's */
  e->v = y[pneu_circuit_cv(c)];
  strncpy(e->what, what, sizeof e->what - 1);
  e->what[sizeof e->what - 1] = '\0';
  return n + 1;
}

static int plc_events(pneu_circuit *c, double t, const double *y, unsigned issued,
                      pneu_event *ev, int n) {
  static const struct { int phase; const char *what; } cmd[] = {
      {PNEU_PHASE_SLOW, "B: slow down, drain throttled"},
      {PNEU_PHASE_BRAKE, "D: brake commanded"},
      {PNEU_PHASE_CLOSED, "C: supply and drain closed"},
      {PNEU_PLC_SENSED_SLOW, "B sensed (feedback): issued after control.fb.delay"},
      {PNEU_PLC_SENSED_BRAKE, "D sensed (feedback): issued after control.fb.delay"}};
  for (size_t i = 0; i < sizeof cmd / sizeof cmd[0]; ++i)
    if (issued & (1u << cmd[i].phase)) {
      const int k = n;
      n = pneu_circuit_push_event(ev, n, t, y, c, PNEU_EVENT_COMMAND, cmd[i].what);
      /* a command event carries the command's phase */
      if (n > k && cmd[i].phase < PNEU_PLC_SENSED_SLOW) ev[k].phase = cmd[i].phase;
    }
  return n;
}

/* Transition of a body and the event text. */
static int body_event(pneu_circuit *c, const pneu_body *b, int *mode, int which, double *x,
                      double *v, double F, double Fx, double t, const double *y, pneu_event *ev,
                      int n, pneu_event_kind kind, const char *who) {
  int old = *mode;
  *mode = pneu_body_transition(b, old, which, x, v, F, Fx);
  if (*mode != old) {
    char what[64];
    snprintf(what, sizeof what, "%s: %s -> %s", who, pneu_body_mode_name(old),
             pneu_body_mode_name(*mode));
    n = pneu_circuit_push_event(ev, n, t, y, c, kind, what);
  }
  return n;
}

/* Whether a held body's breakaway indicator already points to slipping. */
static int should_leave(int mode, const double g[2]) {
  switch (mode) {
    case PNEU_BODY_STICK:
      return g[0] > 0 ? 0 : (g[1] < 0 ? 1 : -1);
    case PNEU_BODY_AT_LO:
      return g[0] > 0 ? 0 : -1;
    case PNEU_BODY_AT_HI:
      return g[0] < 0 ? 0 : -1;
    default:
      return -1;
  }
}

static int check_stopped(pneu_circuit *c, double t, const double *y, pneu_event *ev, int n) {
  if (!c->m.stopped && c->m.body[c->ctl] == PNEU_BODY_STICK && c->m.plc.brake &&
      (c->m.alpha[0] || c->m.piston[0] == PNEU_BODY_AT_LO)) {
    c->m.stopped = 1;
    c->m.plc.phase = PNEU_PHASE_STOPPED;
    /* the brake is engaged; say whether it holds with a force (brake.k_t or brake.mu 0, or no
     * pressure behind it: friction alone holds the carriage) and where the carriage rests */
    pneu_eval e;
    pneu_circuit_eval(c, y, &e);
    char what[96]; /* the event keeps its first 63 characters */
    const char *where = c->m.contact[c->ctl] > 0   ? " on the high end stop"
                        : c->m.contact[c->ctl] < 0 ? " on the low end stop"
                                           : "";
    snprintf(what, sizeof what, "%.24s at rest%s, %s", c->body[c->ctl].who, where,
             e.F_brake[0] > 0 ? "braked" : "no brake force");
    n = pneu_circuit_push_event(ev, n, t, y, c, PNEU_EVENT_STOPPED, what);
  }
  return n;
}

/* A switch that follows the sign of its indicator g: on for g > 0, off for g < 0. At g = 0 (a
 * located crossing: the solver restarts on the root and would not see it again) the crossing's
 * direction dir decides, and without one the switch keeps its value. */
static int follow_sign(double g, int dir, int on) {
  return g > 0 ? 1 : g < 0 ? 0 : dir ? dir > 0 : on;
}

/* The switches that are functions of the state: end-stop contacts and α. g: the indicators at
 * (t, y); rootsfound: the located crossings at t, or NULL. Sets *changed if one switched. */
/* The end-stop contact of a body whose stop indicators are g[rc], g[rc + 1] (x and L - x): in
 * contact with the low stop while x < 0, with the high one while L - x < 0. */
static int stop_contact(const double *g, const int *rootsfound, int rc, int contact) {
  const int lo = !follow_sign(g[rc], rootsfound ? rootsfound[rc] : 0, contact >= 0);
  const int hi = !follow_sign(g[rc + 1], rootsfound ? rootsfound[rc + 1] : 0, contact <= 0);
  return lo ? -1 : hi ? 1 : 0;
}

static int update_switches(pneu_circuit *c, double t, const double *y, const double *g,
                           const int *rootsfound, pneu_event *ev, int n, int *changed) {
  for (int k = 0; k < c->nbodies; ++k) { /* the bodies' end stops */
    const int ck = stop_contact(g, rootsfound, c->body[k].root_stop, c->m.contact[k]);
    if (ck == c->m.contact[k]) continue;
    char what[64];
    c->m.contact[k] = ck;
    snprintf(what, sizeof what, "%.24s %s", c->body[k].who,
             ck ? "end-stop contact" : "left the end stop");
    n = pneu_circuit_push_event(ev, n, t, y, c, PNEU_EVENT_STOP, what);
    *changed = 1;
  }
  /* α: P5 above the engage pressure (pressure-applied), the pad on the rail (spring-applied) */
  for (int k = 0; k < c->nbrakes; ++k) {
    const pneu_cbrake *br = &c->brake[k];
    const int ra = br->root;
    const int alpha = br->ix < 0
                          ? follow_sign(g[ra], rootsfound ? rootsfound[ra] : 0, c->m.alpha[k])
                          : c->m.piston[k] == PNEU_BODY_AT_LO;
    if (alpha == c->m.alpha[k]) continue;
    char what[64];
    c->m.alpha[k] = alpha;
    snprintf(what, sizeof what, "%.24s %s", br->who, alpha ? "engaged" : "released");
    n = pneu_circuit_push_event(ev, n, t, y, c, PNEU_EVENT_BRAKE, what);
    *changed = 1;
  }
  /* switched edges (check valves): open while their indicator is positive */
  for (int k = 0; k < c->net.nedges; ++k) {
    const int r = c->root_edge[k];
    if (r < 0) continue;
    const int open = follow_sign(g[r], rootsfound ? rootsfound[r] : 0, c->m.edge[k]);
    if (open != c->m.edge[k]) {
      char what[64];
      c->m.edge[k] = open;
      snprintf(what, sizeof what, "%s: %s %s", c->net.edge[k].name,
               c->net.edge[k].ops->switch_name, open ? "opened" : "closed");
      n = pneu_circuit_push_event(ev, n, t, y, c, PNEU_EVENT_VALVE, what);
      *changed = 1;
    }
  }
  return n;
}

/* pneu_circuit_settle, with the crossings located at t (or NULL). */
static int settle(pneu_circuit *c, double t, double *y, const int *rootsfound, pneu_event *ev,
                  int n) {
  const pneu_layout *L = &c->L;
  double g[PNEU_MAX_ROOTS];
  for (int pass = 0; pass < 8; ++pass) {
    int changed = 0;
    pneu_eval e;
    eval_mech(c, y, &e); /* the indicators need forces only */
    roots_eval(c, t, y, &e, g);
    n = update_switches(c, t, y, g, rootsfound, ev, n, &changed);
    if (c->root_prop >= 0) n = pneu_prop_settle(c, t, y, ev, n, &changed);
    /* thresholds already crossed */
    c->m.plc.t_now = t;
    for (int i = 0; i < PNEU_PLC_NROOTS; ++i) {
      if (pneu_plc_armed(&c->m.plc, i) && g[c->root_plc + i] >= 0) {
        unsigned issued = pneu_plc_fire(&c->m.plc, i, +1);
        if (issued) changed = 1;
        n = plc_events(c, t, y, issued, ev, n);
      }
    }
    /* held bodies pushed beyond breakaway */
    int w;
    for (int k = 0; k < c->nbodies; ++k) {
      pneu_cbody *b = &c->body[k];
      if ((w = should_leave(c->m.body[k], g + b->root)) >= 0) {
        n = body_event(c, &b->body, &c->m.body[k], w, &y[b->ix], &y[b->iv], e.F_body[k],
                       pneu_pad_force(c, &e, k), t, y, ev, n, PNEU_EVENT_FRICTION, b->who);
        changed = 1;
      }
    }
    for (int k = 0; k < c->nbrakes; ++k) {
      pneu_cbrake *br = &c->brake[k];
      if (br->ix >= 0 && (w = should_leave(c->m.piston[k], g + br->root)) >= 0) {
        char who[PNEU_NETLIST_NAME + 8];
        snprintf(who, sizeof who, "%s piston", br->who);
        n = body_event(c, &br->piston, &c->m.piston[k], w, &y[br->ix], &y[br->iv],
                       e.F_piston[k], 0.0, t, y, ev, n, PNEU_EVENT_SPOOL, who);
        changed = 1;
      }
    }
    if (c->root_spool >= 0)
      for (int i = 0; i < c->nspools; ++i) {
        if ((w = should_leave(c->m.spool[i], g + c->root_spool + PNEU_BODY_NROOTS * i)) >= 0) {
          n = body_event(c, &c->spool[i], &c->m.spool[i], w, &y[L->xs[i]], &y[L->vs[i]],
                         e.F_spool[i], 0.0, t, y, ev, n, PNEU_EVENT_SPOOL, c->spool_def[i].who);
          changed = 1;
        }
      }
    if (c->root_valve >= 0) n = pneu_valve_timing_sync(c, t, y, ev, n, &changed);
    n = pneu_dirvalve_sync(c, t, y, ev, n, &changed);
    n += pneu_lift_sync(c, y, &changed);
    if (c->sig.nsrc > 0) n = pneu_signals_fire(c, t, y, NULL, g, ev, n, &changed);
    if (c->sig.plc >= 0) /* the PLC's commands from signals, as its own would be issued */
      n = plc_events(c, t, y, pneu_signals_follow_plc(c, &changed), ev, n);
    if (!changed) break;
  }
  return check_stopped(c, t, y, ev, n);
}

int pneu_circuit_settle(pneu_circuit *c, double t, double *y, pneu_event *ev, int n) {
  return settle(c, t, y, NULL, ev, n);
}

int pneu_circuit_handle(pneu_circuit *c, double t, double *y, const int *rootsfound,
                        pneu_event *ev) {
  const pneu_layout *L = &c->L;
  int n = 0;
  /* Switches first (PLC commands, α, end-stop contacts): they change what the bodies feel, so
   * the bodies' transitions below see the forces valid after this instant. */
  c->m.plc.t_now = t;
  for (int i = 0; i < PNEU_PLC_NROOTS; ++i)
    if (rootsfound[c->root_plc + i])
      n = plc_events(c, t, y, pneu_plc_fire(&c->m.plc, i, rootsfound[c->root_plc + i]), ev, n);
  /* α and the end-stop contacts, by the sign of their indicators (the direction at a root) */
  pneu_eval e;
  double g[PNEU_MAX_ROOTS];
  int changed = 0;
  if (c->root_prop >= 0) n = pneu_prop_handle(c, t, y, rootsfound + c->root_prop, ev, n);
  if (c->root_valve >= 0)
    n = pneu_valve_timing_handle(c, t, y, rootsfound + c->root_valve, ev, n);
  n = pneu_dirvalve_handle(c, t, y, rootsfound, ev, n);
  n = pneu_lift_handle(c, t, y, rootsfound, ev, n);
  eval_mech(c, y, &e);
  roots_eval(c, t, y, &e, g);
  n = update_switches(c, t, y, g, rootsfound, ev, n, &changed);
  if (c->sig.nsrc > 0) n = pneu_signals_fire(c, t, y, rootsfound, g, ev, n, &changed);
  eval_mech(c, y, &e); /* forces after the switches; no temperatures or flows are needed here */
  for (int k = 0; k < c->nbodies; ++k) {
    pneu_cbody *b = &c->body[k];
    for (int w = 0; w < PNEU_BODY_NROOTS; ++w)
      if (rootsfound[b->root + w]) {
        n = body_event(c, &b->body, &c->m.body[k], w, &y[b->ix], &y[b->iv], e.F_body[k],
                       pneu_pad_force(c, &e, k), t, y, ev, n, PNEU_EVENT_FRICTION, b->who);
        break;
      }
  }
  for (int k = 0; k < c->nbrakes; ++k) {
    pneu_cbrake *br = &c->brake[k];
    for (int w = 0; br->ix >= 0 && w < PNEU_BODY_NROOTS; ++w)
      if (rootsfound[br->root + w]) {
        char who[PNEU_NETLIST_NAME + 8];
        snprintf(who, sizeof who, "%s piston", br->who);
        n = body_event(c, &br->piston, &c->m.piston[k], w, &y[br->ix], &y[br->iv],
                       e.F_piston[k], 0.0, t, y, ev, n, PNEU_EVENT_SPOOL, who);
        break;
      }
  }
  if (c->root_spool >= 0)
    for (int i = 0; i < c->nspools; ++i) {
      for (int w = 0; w < PNEU_BODY_NROOTS; ++w)
        if (rootsfound[c->root_spool + PNEU_BODY_NROOTS * i + w]) {
          n = body_event(c, &c->spool[i], &c->m.spool[i], w, &y[L->xs[i]], &y[L->vs[i]],
                         e.F_spool[i], 0.0, t, y, ev, n, PNEU_EVENT_SPOOL, c->spool_def[i].who);
          break;
        }
    }
  /* and whatever the new modes now imply */
  return settle(c, t, y, rootsfound, ev, n);
}

void pneu_circuit_initial(pneu_circuit *c, double *y) {
  const pneu_params *p = &c->p;
  const pneu_layout *L = &c->L;
  const double pa = c->p_amb;
  for (int i = 0; i < L->n; ++i) y[i] = 0.0;
  memset(&c->m, 0, sizeof c->m);
  pneu_signals_start(c, 0.0);
  pneu_plc_start(&c->m.plc, p->control.level);
  c->m.plc.strategy = p->control.strategy;
  c->m.plc.delay = p->control.fb.delay;
  if (c->sig.plc >= 0) { /* its commands from signals */
    int changed = 0;
    (void)pneu_signals_follow_plc(c, &changed);
  }
  if (L->u >= 0) pneu_prop_start(c, y);
  for (int i = 0; i < c->net.nnodes; ++i) /* netlist chambers start at the atmosphere */
    if (c->net.node[i].kind == PNEU_NODE_CHAMBER) y[c->net.node[i].ch.ip] = pa;
  const int *r = c->role_ip; /* the initial values of the roles' chambers */
  y[r[PNEU_ROLE_SIDE1]] = p->initial.p1;
  y[r[PNEU_ROLE_SIDE2]] = p->initial.p2;
  y[r[PNEU_ROLE_SENSOR1]] = y[r[PNEU_ROLE_SENSOR2]] = p->initial.p_sensor;
  /* a spring-applied brake starts released (its channel at supply, its piston on the released
   * stop), a pressure-applied one vented; the role's brake channel as the first brake's */
  y[r[PNEU_ROLE_BRAKE]] = pneu_circuit_brake(c)->type == PNEU_BRAKE_SPRING ? p->gas.p_supply : pa;
  for (int k = 0; k < c->nbrakes; ++k) {
    const pneu_cbrake *br = &c->brake[k];
    const pneu_brake_params *bq = pneu_circuit_brakep(c, k);
    y[br->ip] = bq->type == PNEU_BRAKE_SPRING ? p->gas.p_supply : pa;
    if (br->ix < 0) continue;
    y[br->ix] = bq->gap;
    c->m.piston[k] = PNEU_BODY_AT_HI;
  }
  for (int i = 0; i < c->net.nnodes; ++i) /* energy balance: gas starts at T_м */
    if (c->net.node[i].iT >= 0) y[c->net.node[i].iT] = p->gas.T_supply;
  for (int i = 0; i < c->nspools; ++i) c->m.spool[i] = PNEU_BODY_AT_LO;
  /* the bodies at rest; against the low stop: in static equilibrium on the stop spring */
  for (int k = 0; k < c->nbodies; ++k) {
    const pneu_cbody *b = &c->body[k];
    const pneu_carriage_params *bq = pneu_circuit_bodyp(c, k);
    double xk = bq->x_init;
    const double Fk = pneu_cbody_pressure_force(b, y) - bq->F_ext;
    if (xk == 0.0 && Fk < 0.0) xk = Fk / bq->stop_stiffness;
    y[b->ix] = xk;
    c->m.contact[k] = xk < 0 ? -1 : 0;
    c->m.body[k] = PNEU_BODY_STICK;
  }
  pneu_event scratch[PNEU_MAX_EVENTS_PER_STEP];
  (void)pneu_circuit_settle(c, 0.0, y, scratch, 0);
}

void pneu_circuit_output(const pneu_circuit *c, double t, const double *y, double *row) {
  const pneu_layout *L = &c->L;
  pneu_eval e;
  pneu_circuit_eval(c, y, &e);
  const pneu_cbody *b0 = &c->body[0]; /* the standard columns' body: the first */
  const double v = y[b0->iv];
  const int mode = c->m.body[0];
  const double F_pad = pneu_pad_force(c, &e, 0);
  const double fric = pneu_body_friction(&b0->body, mode, e.F_body[0], F_pad);
  row[PNEU_COL_TIME] = t;
  row[PNEU_COL_X] = y[b0->ix];
  row[PNEU_COL_V] = v;
  row[PNEU_COL_A] = pneu_body_accel(&b0->body, mode, v, e.F_body[0], F_pad);
  const int *r = c->role_ip; /* the pressure columns, by role (the pilot's: p_a without one) */
  row[PNEU_COL_P1] = y[r[PNEU_ROLE_SIDE1]];
  row[PNEU_COL_P2] = y[r[PNEU_ROLE_SIDE2]];
  row[PNEU_COL_P3] = y[r[PNEU_ROLE_SENSOR1]];
  row[PNEU_COL_P4] = y[r[PNEU_ROLE_SENSOR2]];
  row[PNEU_COL_P5] = y[r[PNEU_ROLE_BRAKE]];
  row[PNEU_COL_PY] = r[PNEU_ROLE_PILOT] >= 0 ? y[r[PNEU_ROLE_PILOT]] : c->p_amb;
  row[PNEU_COL_T1] = e.T[c->node_p1];
  row[PNEU_COL_T2] = e.T[c->node_p2];
  row[PNEU_COL_FBRAKE] = e.F_brake[0]; /* the first brake's */
  row[PNEU_COL_FFRIC] = fric;
  for (int k = 0; k < PNEU_STD_SPOOLS; ++k) /* the spools' columns are consecutive */
    row[PNEU_COL_XS1 + k] = c->col_spool[k] >= 0 ? y[L->xs[c->col_spool[k]]] : 0.0;
  row[PNEU_COL_XT] = L->xt >= 0 ? y[L->xt] : 0.0;
  row[PNEU_COL_G1] = row[PNEU_COL_G2] = 0.0; /* the columns' flows with their signs, in edge
                                               order (for the trace only: not in the RHS) */
  for (int j = 0; j < c->ncol_edges; ++j) {
    const int k = c->col_edge[j], col = c->net.edge[k].column;
    row[col < 0 ? -col : col] += col < 0 ? -e.G[k] : e.G[k];
  }
  row[PNEU_COL_STAGE] = c->m.plc.phase;
  row[PNEU_COL_MODE] = mode;
  for (int k = 0; k < c->nextra; ++k) {
    const int i = c->extra_node[k];
    row[PNEU_COL_COUNT + k] = c->extra_temp[k] == PNEU_EXTRA_SIGNAL   ? c->m.sig.value[i]
                              : c->extra_temp[k] == PNEU_EXTRA_FLOW   ? e.G[i]
                              : c->extra_temp[k] == PNEU_EXTRA_SPOOL  ? y[L->xs[i]]
                              : c->extra_temp[k] == PNEU_EXTRA_VALVE  ? y[c->dirvalve[i].is]
                              : c->extra_temp[k] == PNEU_EXTRA_BODY_X ? y[c->body[i].ix]
                              : c->extra_temp[k] == PNEU_EXTRA_BODY_V ? y[c->body[i].iv]
                              : c->extra_temp[k] == PNEU_EXTRA_BRAKE_F ? e.F_brake[i]
                              : c->extra_temp[k] == PNEU_EXTRA_BRAKE_XT ? y[c->brake[i].ix]
                              : c->extra_temp[k]                     ? e.T[i]
                                                                     : e.p[i];
  }
}

int pneu_circuit_columns(const pneu_circuit *c, pneu_column_info *out, int max) {
  int n = 0;
  for (int k = 0; k < PNEU_COL_COUNT && n < max; ++k) out[n++] = *pneu_column_std(k);
  for (int k = 0; k < c->nextra && n < max; ++k) {
    if (c->extra_temp[k] == PNEU_EXTRA_SPOOL) { /* as the standard spools' columns: m, panel */
      const char *who = c->spool_def[c->extra_node[k]].who;
      pneu_column_info *in = &out[n++];
      *in = *pneu_column_std(PNEU_COL_XS1);
      snprintf(in->name, sizeof in->name, "xs_%.32s_m", who);
      for (char *q = in->name + 3; *q; ++q) /* letters, digits, '_' */
        if (!((*q >= 'a' && *q <= 'z') || (*q >= 'A' && *q <= 'Z') || (*q >= '0' && *q <= '9')))
          *q = '_';
      snprintf(in->desc, sizeof in->desc, "spool %.32s displacement", who);
      snprintf(in->label, sizeof in->label, "x %.32s", who);
      in->color = -1;
      continue;
    }
    if (c->extra_temp[k] == PNEU_EXTRA_VALVE) { /* a valve's spool position, 0 .. 1 (-1 .. 1) */
      const pneu_dirvalve *v = &c->dirvalve[c->extra_node[k]];
      pneu_column_info *in = &out[n++];
      memset(in, 0, sizeof *in);
      snprintf(in->name, sizeof in->name, "%s", v->state);
      for (char *q = in->name + 2; *q; ++q) /* letters, digits, '_' */
        if (!((*q >= 'a' && *q <= 'z') || (*q >= 'A' && *q <= 'Z') || (*q >= '0' && *q <= '9')))
          *q = '_';
      snprintf(in->unit, sizeof in->unit, "1");
      snprintf(in->desc, sizeof in->desc, "spool position of valve %.24s (0 rest, 1 a, -1 b)",
               v->name);
      in->panel = PNEU_PANEL_NONE;
      in->scale = 1.0;
      in->color = -1;
      continue;
    }
    if (c->extra_temp[k] == PNEU_EXTRA_SIGNAL) { /* a named signal (signals.h): sig_NAME_OUT */
      const char *who = c->sig.name[c->extra_node[k]];
      pneu_column_info *in = &out[n++];
      memset(in, 0, sizeof *in);
      snprintf(in->name, sizeof in->name, "sig_%.40s", who);
      for (char *q = in->name + 4; *q; ++q) /* letters, digits, '_' */
        if (!((*q >= 'a' && *q <= 'z') || (*q >= 'A' && *q <= 'Z') || (*q >= '0' && *q <= '9')))
          *q = '_';
      snprintf(in->unit, sizeof in->unit, "1");
      snprintf(in->desc, sizeof in->desc, "signal %.40s (a solenoid, command or switch)", who);
      in->scale = 1.0;
      in->color = -1;
      continue;
    }
    const int bx = c->extra_temp[k] == PNEU_EXTRA_BODY_X, bv = c->extra_temp[k] == PNEU_EXTRA_BODY_V;
    if (bx || bv) { /* a further body's position or speed, as the carriage's x_m, v_m_s */
      const char *who = c->body[c->extra_node[k]].name;
      pneu_column_info *in = &out[n++];
      *in = *pneu_column_std(bx ? PNEU_COL_X : PNEU_COL_V);
      snprintf(in->name, sizeof in->name, "%s_%.24s_%s", bx ? "x" : "v", who, bx ? "m" : "m_s");
      for (char *q = in->name + 2; *q; ++q) /* a CSV and MAT name: letters, digits, '_' */
        if (!((*q >= 'a' && *q <= 'z') || (*q >= 'A' && *q <= 'Z') || (*q >= '0' && *q <= '9')))
          *q = '_';
      in->color = -1;
      snprintf(in->desc, sizeof in->desc, "%s of body %.24s (eq. 1)", bx ? "position" : "speed",
               who);
      snprintf(in->label, sizeof in->label, "%s %.24s", bx ? "x" : "v", who);
      continue;
    }
    const int bf = c->extra_temp[k] == PNEU_EXTRA_BRAKE_F;
    const int bt = c->extra_temp[k] == PNEU_EXTRA_BRAKE_XT;
    if (bf || bt) { /* a further brake's force or piston position, as F_brake_N, xt_m */
      const char *who = c->brake[c->extra_node[k]].name;
      pneu_column_info *in = &out[n++];
      *in = *pneu_column_std(bf ? PNEU_COL_FBRAKE : PNEU_COL_XT);
      snprintf(in->name, sizeof in->name, "%s_%.24s_%s", bf ? "F_brake" : "xt", who,
               bf ? "N" : "m");
      for (char *q = in->name + (bf ? 8 : 3); *q; ++q) /* letters, digits, '_' */
        if (!((*q >= 'a' && *q <= 'z') || (*q >= 'A' && *q <= 'Z') || (*q >= '0' && *q <= '9')))
          *q = '_';
      in->color = -1;
      snprintf(in->desc, sizeof in->desc, "%s of brake %.24s (eqs. 1-3)",
               bf ? "friction force" : "piston position", who);
      snprintf(in->label, sizeof in->label, "%s %.24s", bf ? "F_т" : "x_т", who);
      continue;
    }
    const int flow = c->extra_temp[k] == PNEU_EXTRA_FLOW;
    const char *who = flow ? c->net.edge[c->extra_node[k]].name : c->net.node[c->extra_node[k]].name;
    char name[PNEU_COLUMN_NAME];
    snprintf(name, sizeof name, "%s%.24s%s", flow ? "G_" : c->extra_temp[k] ? "T" : "p", who,
             flow ? "_kg_s" : c->extra_temp[k] ? "_K" : "_Pa");
    for (char *q = name + 1; *q; ++q) /* a CSV and MAT (MATLAB) name: letters, digits, '_' */
      if (!((*q >= 'a' && *q <= 'z') || (*q >= 'A' && *q <= 'Z') || (*q >= '0' && *q <= '9')))
        *q = '_';
    pneu_column_info *in = &out[n++];
    if (flow) { /* a flow as the standard flows are: kg/s, their panel */
      *in = *pneu_column_std(PNEU_COL_G1);
      snprintf(in->name, sizeof in->name, "%s", name);
      in->color = -1;
    } else if (!pneu_column_derive(name, in)) { /* cannot happen: the name follows the rule */
      memset(in, 0, sizeof *in);
      snprintf(in->name, sizeof in->name, "%s", name);
      in->scale = 1.0;
      in->color = -1;
    }
    if (flow) {
      snprintf(in->desc, sizeof in->desc, "mass flow of %.24s, from its port a to b", who);
      snprintf(in->label, sizeof in->label, "G %.24s", who);
      continue;
    }
    snprintf(in->desc, sizeof in->desc, "chamber %.24s %s", who,
             c->extra_temp[k] ? "temperature" : "pressure (absolute)");
    snprintf(in->label, sizeof in->label, "%s %.24s", c->extra_temp[k] ? "T" : "P", who);
  }
  return n;
}

void pneu_circuit_air(const pneu_circuit *c, const double *y, double *g_supply, double *g_atm,
                      double *m_gas) {
  pneu_eval e;
  pneu_circuit_eval(c, y, &e);
  const pneu_net *n = &c->net;
  double m = 0.0, g_in = 0.0;
  for (int i = 0; i < n->nnodes; ++i)
    if (n->node[i].kind == PNEU_NODE_CHAMBER)
      m += e.p[i] * e.W[i] / (c->p.gas.R * e.T[i]);
    else if (i != c->node_amb) /* out of the supplies: every reservoir but the atmosphere */
      g_in -= e.net[i];
  *g_supply = g_in;
  *g_atm = c->node_amb >= 0 ? e.net[c->node_amb] : 0.0;
  *m_gas = m;
}
