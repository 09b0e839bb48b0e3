/*
 * Component type "body": the rigid body the chambers' pressures push, eq. (1) (the carriage; the
 * equations are src/mech/body.c's, the forces circuit.c's). Its ports a and b are the chambers
 * that push it towards +x and -x on the piston area (netbuild.c checks them).
 *
 * A body carries its own parameters: an inline "params": {...} with the keys of its fragment
 * below (mass, F_ext, friction, x_init, end stops; the rows of the drive table's carriage.*,
 * src/circuit/frag.h, so units, ranges and defaults cannot differ). A body without them takes
 * the group its "params" names, "carriage" (the article's drive: carriage.* of the file).
 * The engine moves one body: pneu_body_params gives it its parameters.
 */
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

const pneu_carriage_params *pneu_engine_body(const pneu_params *p) {
  const pneu_component_def *c = pneu_comp_own_of_kind(&p->netlist, PNEU_COMP_BODY);
  return c ? &c->own_params.body : &p->carriage;
}
