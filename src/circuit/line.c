/*
 * Component type "line": a pneumatic line (hose, tube, or a cylinder body's channel) between two
 * nodes of the netlist, in lumped segments (docs/lines.md).
 *
 * The model is the finite-volume staggered grid of the lumped-segment line models of the
 * pneumatic literature (one mass balance per cell, one momentum balance per face between cells;
 * e.g. the lumped line segments in P. Beater, Pneumatic Drives, Springer 2007, and the
 * segmented line of S. Krichel and O. Sawodny, "Dynamic modeling of pneumatic transmission
 * lines in Matlab/Simulink", 2011; written here from the balance equations), with the
 * friction of a round pipe from the Darcy factor (src/gas/pipe.c). Richer & Hurmuzlu (2000)
 * model a line by a delay L/c and an attenuation; the delay L/c and the quarter-wave resonance
 * c/(4L) are what tests/test_line.c checks this discretisation against.
 *
 * A line of length L and inner diameter d (A = π d²/4) in N segments of length Δ = L/N:
 *   cells i = 1..N   chambers of the network of fixed volume A·Δ; their pressure (and, in the
 *                    energy model, temperature) are states; eqs. (9)-(11) as for any chamber,
 *                    so the wave speed is c = sqrt(k·R·T) (sqrt(R·T) in the isothermal model);
 *   faces            edges whose mass flow q is a state, the momentum balance of the gas column
 *                    of length ℓ between the two nodes they join (the convective term
 *                    ∂(ρw²A)/∂x is neglected: the Mach number in a line stays small):
 *       dq/dt = (A/ℓ)·(p_u - p_d) - f(Re)·q·|q|/(2·ρ·A·d)
 *             = (A/ℓ)·(p_u - p_d) - g(Re)·32·μ·q/(ρ·d²),     g = f·Re/64, Re = |q|·d/(A·μ),
 *       ρ the mean density of the two nodes; in laminar flow g = 1: Hagen-Poiseuille,
 *       Δp = 32·μ·w·ℓ/d², in turbulent flow f of Colebrook-White with the wall roughness ε.
 * The line's near end is where restrictions join it: a restriction whose port names the line
 * flows into cell 1 (at x = 0); faces j = 1..N join cell j to cell j + 1 and cell N to the node
 * at port b (x = L), each of length Δ. With a node at port a as well, cell 1 moves to x = Δ/2
 * and one more face joins that node to it; the two end faces then have length Δ/2. Either way
 * the line holds the volume A·L and the inertia of the column of length L.
 *
 * A line of length 0 vanishes: every port that names it is joined to what its port b is
 * joined to (the network is then exactly the one without the line; tests/test_line.c holds the
 * reference cycle to that). A line between two nodes (port a given) must have a length.
 * With cylinder.ports = one_end, a line joined to chamber 2 (the chamber of volume
 * cylinder.side2) also runs through the cylinder's body: its length is its own plus the
 * stroke.
 *
 * Heat exchange (energy model): a cell's wetted wall is π·d·Δ; pneu_net_wall_area below gives
 * the other chambers' walls.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "circuit/circuit.h"
#include "circuit/frag.h"
#include "circuit/types.h"

/* ---- parameters, lengths and ports ---------------------------------------------------------- */

/* The parameters a line carries (inline "params": {...}, docs/lines.md): keys relative to the
 * instance, offsets in its pneu_line_params; the same rows as the groups line.NAME.* of the
 * drive's table (frag.h), whose defaults they share. */
const pneu_param_info pneu_line_frag[] = {PNEU_LINE_ROWS("", 0, "")};
const size_t pneu_line_nfrag = sizeof pneu_line_frag / sizeof pneu_line_frag[0];

const pneu_line_params *pneu_line_params_of(const pneu_params *p, const pneu_component_def *cd) {
  const pneu_comp_type *t = pneu_comp_type_find(cd->type);
  char group[96];
  size_t off;
  if (!t || t->kind != PNEU_COMP_LINE) return NULL;
  if (cd->own) return &cd->own_params.line; /* its own (an inline "params", --set) */
  if (!pneu_comp_group_offset(t, pneu_comp_group(t, cd, group, sizeof group), &off))
    return NULL;
  /* length (the type's first key) is the first field of pneu_line_params */
  return (const pneu_line_params *)(const void *)((const char *)p + off);
}

/* 1 if the port names the chamber of volume cylinder.side2 */
static int is_side2(const pneu_netlist_def *d, const char *name) {
  const int i = pneu_net_def_find(d, name);
  return i >= 0 && pneu_comp_kind_of(d->c[i].type) == PNEU_COMP_CHAMBER &&
         strcmp(d->c[i].volume, "cylinder.side2") == 0;
}

int pneu_line_body_channel(const pneu_params *p, const pneu_netlist_def *d, int i) {
  const pneu_component_def *cd = &d->c[i];
  return p->cylinder.ports == PNEU_PORTS_ONE_END && (is_side2(d, cd->a) || is_side2(d, cd->b));
}

double pneu_line_length(const pneu_params *p, const pneu_netlist_def *d, int i) {
  const pneu_line_params *lp = pneu_line_params_of(p, &d->c[i]);
  if (!lp) return 0.0;
  return lp->length + (pneu_line_body_channel(p, d, i) ? p->cylinder.stroke : 0.0);
}

int pneu_line_segments(const pneu_params *p, const pneu_netlist_def *d, int i) {
  const pneu_line_params *lp = pneu_line_params_of(p, &d->c[i]);
  if (!lp || !(pneu_line_length(p, d, i) > 0.0)) return 0;
  return (int)lp->segments;
}

int pneu_line_faces(const pneu_params *p, const pneu_netlist_def *d, int i) {
  const int n = pneu_line_segments(p, d, i);
  return n > 0 ? n + (d->c[i].a[0] != '\0') : 0;
}

const char *pneu_line_resolve(const pneu_params *p, const pneu_netlist_def *d, const char *name,
                              char *buf, size_t size) {
  for (int hops = 0; hops <= d->n; ++hops) {
    const int i = pneu_net_def_find(d, name);
    if (i < 0 || pneu_comp_kind_of(d->c[i].type) != PNEU_COMP_LINE) return name;
    if (pneu_line_segments(p, d, i) > 0) {
      snprintf(buf, size, "%s.1", d->c[i].name);
      return buf;
    }
    name = d->c[i].b; /* a vanished line: its ends are one node */
  }
  return NULL; /* a loop of lines (the check reports it) */
}

int pneu_line_port_node(const pneu_circuit *c, const char *name) {
  char buf[PNEU_NETLIST_NAME + 8];
  const char *r = pneu_line_resolve(&c->p, &c->p.netlist, name, buf, sizeof buf);
  return r ? pneu_net_find_node(&c->net, r) : -1;
}

/* ---- states, cells and faces --------------------------------------------------------------- */

void pneu_line_states(pneu_circuit *c) {
  const pneu_params *p = &c->p;
  const pneu_netlist_def *d = &p->netlist;
  const double rho_m = p->gas.p_supply / (p->gas.R * p->gas.T_supply);
  int k = 0;
  while (k < PNEU_NET_MAX_CHAMBERS && c->state_buf[k][0][0]) ++k;
  for (int i = 0; i < d->n; ++i) {
    if (pneu_comp_kind_of(d->c[i].type) != PNEU_COMP_LINE) continue;
    const int n = pneu_line_segments(p, d, i), nf = pneu_line_faces(p, d, i);
    const pneu_line_params *lp = pneu_line_params_of(p, &d->c[i]);
    for (int j = 1; j <= n && k < PNEU_NET_MAX_CHAMBERS; ++j, ++k) {
      char cell[sizeof c->state_buf[0][1] - 1];
      snprintf(cell, sizeof cell, "%.23s.%d", d->c[i].name, j % 100);
      memcpy(c->state_buf[k][1], cell, sizeof cell);
      snprintf(c->state_buf[k][0], sizeof c->state_buf[0][0], "p%s", cell);
      c->state_ip[k] = pneu_circuit_add_state(c, c->state_buf[k][0], "Pa", p->gas.p_supply);
    }
    /* a flow's scale: the line's area at 10 m/s at the supply's density */
    const double q_scale = rho_m * pneu_area_of_diameter(lp ? lp->d : 0.0) * 10.0;
    for (int j = 0; j < nf && c->nfaces < PNEU_NET_MAX_EDGES; ++j, ++c->nfaces) {
      char fn[sizeof c->face_buf[0][1] - 1];
      snprintf(fn, sizeof fn, "%.23s:%d", d->c[i].name, j % 100);
      memcpy(c->face_buf[c->nfaces][1], fn, sizeof fn);
      snprintf(c->face_buf[c->nfaces][0], sizeof c->face_buf[0][0], "q%s", fn);
      (void)pneu_circuit_add_state(c, c->face_buf[c->nfaces][0], "kg/s", q_scale);
    }
  }
}

void pneu_line_add_cells(pneu_circuit *c) {
  const pneu_params *p = &c->p;
  const pneu_netlist_def *d = &p->netlist;
  for (int i = 0; i < d->n; ++i) {
    if (pneu_comp_kind_of(d->c[i].type) != PNEU_COMP_LINE) continue;
    const int n = pneu_line_segments(p, d, i);
    if (n == 0) continue;
    const pneu_line_params *lp = pneu_line_params_of(p, &d->c[i]);
    const double A = pneu_area_of_diameter(lp->d), dx = pneu_line_length(p, d, i) / n;
    for (int j = 1; j <= n; ++j) {
      char name[PNEU_NETLIST_NAME + 8];
      snprintf(name, sizeof name, "%s.%d", d->c[i].name, j);
      const int ip = pneu_circuit_pressure_state(c, name);
      int k = 0; /* the name that lives as long as the circuit */
      while (k < PNEU_NET_MAX_CHAMBERS && strcmp(c->state_buf[k][1], name) != 0) ++k;
      if (ip < 0 || k >= PNEU_NET_MAX_CHAMBERS) continue;
      const pneu_chamber_def ch = {.name = c->state_buf[k][1], .law = PNEU_VOL_FIXED,
                                   .W0 = A * dx, .ix = -1, .iv = -1, .ip = ip,
                                   .A_wall = PNEU_PI * lp->d * dx};
      (void)pneu_net_add_chamber(&c->net, &ch);
    }
  }
}

void pneu_line_add_faces(pneu_circuit *c) {
  const pneu_params *p = &c->p;
  const pneu_netlist_def *d = &p->netlist;
  int f = 0;
  for (int i = 0; i < d->n; ++i) {
    if (pneu_comp_kind_of(d->c[i].type) != PNEU_COMP_LINE) continue;
    const int n = pneu_line_segments(p, d, i), nf = pneu_line_faces(p, d, i);
    if (n == 0) continue;
    const pneu_component_def *cd = &d->c[i];
    const pneu_line_params *lp = pneu_line_params_of(p, cd);
    const double dx = pneu_line_length(p, d, i) / n;
    const int has_a = cd->a[0] != '\0';
    for (int j = 0; j < nf && f < c->nfaces; ++j, ++f) {
      /* face j joins cell j - has_a (cell 0: the node at a) to cell j - has_a + 1 (cell n + 1:
       * the node at b); cells are named NAME.1 .. NAME.n */
      char left[PNEU_NETLIST_NAME + 8], right[PNEU_NETLIST_NAME + 8];
      const int l = j - has_a + 1, r = j - has_a + 2;
      snprintf(left, sizeof left, "%s.%d", cd->name, l);
      snprintf(right, sizeof right, "%s.%d", cd->name, r);
      pneu_edge_def e;
      memset(&e, 0, sizeof e);
      e.name = c->face_buf[f][1];
      e.type = pneu_comp_type_find(cd->type)->name; /* static: a description outlives c */
      e.ops = &pneu_line_face_ops;
      e.restriction_off = 0;
      e.a = l < 1 ? pneu_line_port_node(c, cd->a) : pneu_net_find_node(&c->net, left);
      e.b = r > n ? pneu_line_port_node(c, cd->b) : pneu_net_find_node(&c->net, right);
      e.open = pneu_open_shut();
      const int half = has_a && (j == 0 || j == nf - 1);
      e.face = (pneu_line_face){.iq = c->L.n, .area = pneu_area_of_diameter(lp->d),
                                .length = half ? 0.5 * dx : dx, .d = lp->d,
                                .rr = lp->roughness / lp->d};
      /* the face's flow state: found by its name */
      for (int s = 0; s < c->L.n; ++s)
        if (c->state_name[s] == c->face_buf[f][0]) e.face.iq = s;
      if (e.a < 0 || e.b < 0) continue;
      (void)pneu_net_add_edge(&c->net, &e);
    }
  }
}

/* ---- the momentum balance of a face -------------------------------------------------------- */

static double face_rho(const pneu_circuit *c, const pneu_eval *e, int a, int b) {
  const double R = c->p.gas.R;
  return 0.5 * (e->p[a] / (R * e->T[a]) + e->p[b] / (R * e->T[b]));
}

/* The terms of face ed's momentum balance at its flow q = y[iq]: the mean density ρ of its two
 * nodes, the Reynolds number and the friction ratio g (Churchill over Poiseuille, eqs. above). */
typedef struct face_terms {
  double q, rho, Re, g;
} face_terms;

static face_terms face_eval(const pneu_circuit *c, const double *y, const pneu_eval *e,
                            const pneu_edge *ed) {
  const pneu_line_face *f = &ed->face;
  face_terms t = {.q = y[f->iq], .rho = face_rho(c, e, ed->a, ed->b)};
  t.Re = fabs(t.q) * f->d / (f->area * c->p.line.mu);
  t.g = pneu_pipe_friction_ratio(t.Re, f->rr);
  return t;
}

void pneu_line_rhs(const pneu_circuit *c, const double *y, const pneu_eval *e, double *ydot) {
  if (c->nfaces == 0) return;
  const double mu = c->p.line.mu;
  for (int k = 0; k < c->net.nedges; ++k) {
    const pneu_edge *ed = &c->net.edge[k];
    if (ed->ops != &pneu_line_face_ops) continue;
    const pneu_line_face *f = &ed->face;
    const face_terms t = face_eval(c, y, e, ed);
    ydot[f->iq] = f->area / f->length * (e->p[ed->a] - e->p[ed->b]) -
                  t.g * 32.0 * mu * t.q / (t.rho * f->d * f->d);
  }
}

/* ∂ρ_i/∂p_i of a node: ρ = p/(R·T(p)) */
static double drho_dp(const pneu_circuit *c, const pneu_eval *e, int i) {
  const pneu_gas *gas = &c->p.gas;
  const double T = e->T[i];
  return (1.0 - e->p[i] * pneu_gas_temperature_dp_T(gas, e->p[i], T) / T) / (gas->R * T);
}

void pneu_line_jacobian(const pneu_circuit *c, const double *y, const pneu_eval *e, double *J,
                        int n) {
  if (c->nfaces == 0) return;
  const double mu = c->p.line.mu;
  for (int k = 0; k < c->net.nedges; ++k) {
    const pneu_edge *ed = &c->net.edge[k];
    if (ed->ops != &pneu_line_face_ops) continue;
    const pneu_line_face *f = &ed->face;
    double *row = J + (size_t)f->iq * (size_t)n;
    const face_terms t = face_eval(c, y, e, ed);
    const double q = t.q, rho = t.rho, Re = t.Re, g = t.g;
    const double K = 32.0 * mu / (f->d * f->d);
    double dg = 0.0; /* g'(Re)·Re by a central difference (g is smooth; 1 below Re = 1) */
    if (Re > 1.0) {
      const double h = 1e-4 * Re;
      dg = (pneu_pipe_friction_ratio(Re + h, f->rr) - pneu_pipe_friction_ratio(Re - h, f->rr)) /
           (2.0 * h) * Re;
    }
    const double Phi = g * K * q / rho;
    row[f->iq] += -K / rho * (g + dg);
    const pneu_node *na = &c->net.node[ed->a], *nb = &c->net.node[ed->b];
    if (na->kind == PNEU_NODE_CHAMBER)
      row[na->ch.ip] += f->area / f->length + Phi / rho * 0.5 * drho_dp(c, e, ed->a);
    if (nb->kind == PNEU_NODE_CHAMBER)
      row[nb->ch.ip] += -f->area / f->length + Phi / rho * 0.5 * drho_dp(c, e, ed->b);
  }
}

/* ---- edge operations of a face -------------------------------------------------------------- */

/* Not called: the circuit reads a face's flow from its state (flow_is_state). */
static double face_flow(const pneu_circuit *c, const pneu_edge *ed, int k, const pneu_eval *e) {
  (void)c;
  (void)ed;
  return e->G[k];
}

static void face_grad(const pneu_circuit *c, const pneu_edge *ed, int k, const pneu_eval *e,
                      pneu_jport pa, pneu_jport pb, double *ga, double *gb) {
  (void)c;
  (void)k;
  (void)e;
  (void)pa;
  (void)pb;
  if (ga) ga[ed->face.iq] -= 1.0; /* ∂q/∂q = 1, out of a, into b */
  if (gb) gb[ed->face.iq] += 1.0;
}

const pneu_edge_ops pneu_line_face_ops = {.flow = face_flow, .grad = face_grad, .flow_is_state = 1};

/* ---- wetted walls (energy model with heat exchange) ---------------------------------------- */

double pneu_net_wall_area(const pneu_chamber_def *ch, double W) {
  if (ch->A_wall > 0.0) return ch->A_wall;
  switch (ch->law) {
    case PNEU_VOL_SIDE_LO:
    case PNEU_VOL_SIDE_HI: { /* piston face and end cap, and the bore's wall over the chamber */
      const double perimeter = sqrt(4.0 * PNEU_PI * ch->area);
      return 2.0 * ch->area + perimeter * W / ch->area;
    }
    case PNEU_VOL_FIXED:
    case PNEU_VOL_PLUNGER:
    default: /* a sphere of the chamber's volume: the least wall a volume can have */
      return cbrt(36.0 * PNEU_PI * W * W);
  }
}
