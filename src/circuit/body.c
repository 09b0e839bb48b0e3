/*
 * Component type "body": the rigid body the chambers' pressures push, eq. (1) (the equations are
 * src/mech/body.c's, the forces circuit.c's). Its ports a and b are the chambers that push it
 * towards +x and -x on the piston area (netbuild.c checks them). A netlist has up to
 * PNEU_MAX_BODIES: the first is the carriage (x, v), each further one has its own states and
 * indicators (pneu_xbody, circuit.c) and the chambers of volume NAME.side1, NAME.side2.
 *
 * A body carries its own parameters: an inline "params": {...} with the keys of its fragment
 * below (mass, F_ext, friction, x_init, end stops; the rows of the drive table's carriage.*,
 * src/circuit/frag.h, so units, ranges and defaults cannot differ). A body without them takes
 * the group its "params" names, "carriage" (the article's drive: carriage.* of the file).
 * The engine reads a body's parameters where they are, its instance's own or its group
 * (pneu_engine_body_offset); nothing is copied over the group. carriage.* stays the old file's
 * name of the article's body: with one body carrying its own parameters and none reading the
 * group, carriage.KEY is that body's KEY (pneu_param_alias, types.c).
 */
#include <stddef.h>
#include <string.h>

#include "circuit/circuit.h"
#include "circuit/frag.h"
#include "circuit/parts.h"
#include "circuit/types.h"

#define PNEU_CYL_(f) offsetof(pneu_body_own, f)
const pneu_param_info pneu_body_frag[] = {
    PNEU_CARRIAGE_ROWS("", 0),
    PNEU_ROW_REAL("bore", PNEU_CYL_(bore), 0, 0, 1, 0, "m", "D", "(1)", "assumed",
                  "its cylinder's piston diameter, A_a = π D²/4 (0: the drive's cylinder.bore)"),
    PNEU_ROW_REAL("rod", PNEU_CYL_(rod), 0, 0, 1, 0, "m", "d", "(1)", "assumed",
                  "its piston rod's diameter on the port-b side, A_b = π (D² - d²)/4 (0: "
                  "rodless, two equal areas)"),
    PNEU_ROW_REAL("stroke", PNEU_CYL_(stroke), 0, 0, 10, 0, "m", "L", "(13)", "assumed",
                  "its cylinder's stroke, the high end stop (0: the drive's cylinder.stroke)"),
    PNEU_ROW_REAL("x01", PNEU_CYL_(x01), 0, 0, 1, 0, "m", "x_01", "(12)", "assumed",
                  "dead length of its side 1, W_a = A_a (x + x01) (0: the drive's cylinder.x01)"),
    PNEU_ROW_REAL("x02", PNEU_CYL_(x02), 0, 0, 1, 0, "m", "x_02", "(13)", "assumed",
                  "dead length of its side 2, W_b = A_b (L - x + x02) (0: the drive's "
                  "cylinder.x02)"),
};
const size_t pneu_body_nfrag = sizeof pneu_body_frag / sizeof pneu_body_frag[0];

pneu_body_cyl pneu_body_cylinder(const pneu_params *p, const pneu_netlist_def *d, int k) {
  const pneu_cylinder_params *dc = &p->cylinder; /* the drive's: the article's instance's */
  const pneu_body_own *own = NULL;
  for (int i = 0, nb = 0; d && i < d->n; ++i)
    if (pneu_comp_kind_of(d->c[i].type) == PNEU_COMP_BODY && nb++ == k) {
      if (d->c[i].own) own = (const pneu_body_own *)(const void *)&d->c[i].own_params;
      break;
    }
  pneu_body_cyl g = {.bore = own && own->bore > 0 ? own->bore : dc->bore,
                     .rod = own ? own->rod : 0.0,
                     .stroke = own && own->stroke > 0 ? own->stroke : dc->stroke,
                     .x01 = own && own->x01 > 0 ? own->x01 : dc->x01,
                     .x02 = own && own->x02 > 0 ? own->x02 : dc->x02};
  g.Sa = PNEU_PI * g.bore * g.bore / 4;
  g.Sb = g.rod > 0 ? PNEU_PI * (g.bore * g.bore - g.rod * g.rod) / 4 : g.Sa;
  return g;
}

int pneu_body_index(const pneu_netlist_def *d, const char *name) {
  for (int i = 0, nb = 0; d && name && i < d->n; ++i) {
    if (pneu_comp_kind_of(d->c[i].type) != PNEU_COMP_BODY) continue;
    if (strcmp(d->c[i].name, name) == 0) return nb < PNEU_MAX_BODIES ? nb : -1;
    ++nb;
  }
  return -1;
}

int pneu_part_body(const pneu_netlist_def *d, int i) {
  const int k = d && i >= 0 && i < d->n && d->c[i].a[0] ? pneu_body_index(d, d->c[i].a) : -1;
  return k >= 0 ? k : 0;
}

int pneu_netlist_ctl_body(const pneu_netlist_def *d) {
  for (int i = 0; d && i < d->n; ++i) {
    const pneu_comp_type *t = pneu_comp_type_find(d->c[i].type);
    if (t && t->part && t->part->role == PNEU_PART_CONTROLLER) return pneu_part_body(d, i);
  }
  return 0; /* the article's implicit PLC: the first */
}

/* The first component of kind k with its own parameters, NULL if none. */
const pneu_component_def *pneu_comp_own_of_kind(const pneu_netlist_def *d, int kind) {
  for (int i = 0; i < d->n; ++i)
    if (pneu_comp_kind_of(d->c[i].type) == kind) return d->c[i].own ? &d->c[i] : NULL;
  return NULL;
}

/* The offset in pneu_params of the parameters of the first component of kind k (its own, else
 * its group's), else of the group at off (the article's, which the engine's implicit part reads). */
size_t pneu_engine_kind_offset(const pneu_params *p, int kind, size_t off) {
  const pneu_netlist_def *d = &p->netlist;
  for (int i = 0; i < d->n; ++i) {
    const pneu_comp_type *t = pneu_comp_type_find(d->c[i].type);
    if (!t || (int)t->kind != kind) continue;
    size_t o;
    return pneu_comp_params_offset(t, d, i, &o) ? o : off;
  }
  return off;
}

size_t pneu_engine_body_offset(const pneu_params *p) {
  return pneu_engine_kind_offset(p, PNEU_COMP_BODY, offsetof(pneu_params, carriage));
}

const pneu_carriage_params *pneu_engine_body(const pneu_params *p) {
  return (const pneu_carriage_params *)(const void *)((const char *)p +
                                                      pneu_engine_body_offset(p));
}
