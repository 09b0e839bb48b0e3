/*
 * Component type "brake": the brake cylinders ПЦ2/ПЦ3, eqs. (1)-(3) (the forces and the piston
 * are circuit.c's). Port a is the chamber that drives it (its control channel), port b the body
 * its pads hold (netbuild.c checks them).
 *
 * A brake carries its own parameters: an inline "params": {...} with the keys of its fragment
 * below (type, bore, force ratios, spring, piston, channel volume; the rows of the drive table's
 * brake.*, src/circuit/frag.h). A brake without them takes the group its "params" names,
 * "brake" (the article's drive: brake.* of the file). The engine has one brake:
 * pneu_brake_params gives it its parameters.
 */
#include "circuit/circuit.h"
#include "circuit/frag.h"
#include "circuit/types.h"

const pneu_param_info pneu_brake_frag[] = {PNEU_BRAKE_ROWS("", 0)};
const size_t pneu_brake_nfrag = sizeof pneu_brake_frag / sizeof pneu_brake_frag[0];

const pneu_brake_params *pneu_engine_brake(const pneu_params *p) {
  const pneu_component_def *c = pneu_comp_own_of_kind(&p->netlist, PNEU_COMP_BRAKE);
  return c ? &c->own_params.brake : &p->brake;
}
