/*
 * Component type "brake": the brake cylinders ПЦ2/ПЦ3, eqs. (1)-(3) (the forces and the piston
 * are circuit.c's). Port a is the chamber that drives it (its control channel), port b the body
 * its pads hold (netbuild.c checks them).
 *
 * A brake carries its own parameters: an inline "params": {...} with the keys of its fragment
 * below (type, bore, force ratios, spring, piston, channel volume; the rows of the drive table's
 * brake.*, src/circuit/frag.h). A brake without them takes the group its "params" names,
 * "brake" (the article's drive: brake.* of the file). The engine reads the brake's parameters
 * where they are (pneu_engine_brake_offset): its own or its group, never a copy; brake.* stays
 * the old file's name of the article's brake (pneu_param_alias, types.c).
 */
#include <stddef.h>

#include "circuit/circuit.h"
#include "circuit/frag.h"
#include "circuit/types.h"

const pneu_param_info pneu_brake_frag[] = {PNEU_BRAKE_ROWS("", 0)};
const size_t pneu_brake_nfrag = sizeof pneu_brake_frag / sizeof pneu_brake_frag[0];

size_t pneu_engine_brake_offset(const pneu_params *p) {
  return pneu_engine_kind_offset(p, PNEU_COMP_BRAKE, offsetof(pneu_params, brake));
}

const pneu_brake_params *pneu_engine_brake(const pneu_params *p) {
  return (const pneu_brake_params *)(const void *)((const char *)p +
                                                   pneu_engine_brake_offset(p));
}
