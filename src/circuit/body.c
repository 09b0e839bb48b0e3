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

#include "circuit/circuit.h"
#include "circuit/frag.h"
#include "circuit/types.h"

const pneu_param_info pneu_body_frag[] = {PNEU_CARRIAGE_ROWS("", 0)};
const size_t pneu_body_nfrag = sizeof pneu_body_frag / sizeof pneu_body_frag[0];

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
