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
#include <string.h>

#include "circuit/circuit.h"
#include "circuit/frag.h"
#include "circuit/types.h"

const pneu_param_info pneu_brake_frag[] = {PNEU_BRAKE_ROWS("", 0)};
const size_t pneu_brake_nfrag = sizeof pneu_brake_frag / sizeof pneu_brake_frag[0];

int pneu_brake_channel_of(const pneu_netlist_def *d, const char *vol) {
  const char *dot = strrchr(vol, '.');
  if (!dot || strcmp(dot, ".channel") != 0) return -1;
  const size_t len = (size_t)(dot - vol);
  if (len == 5 && strncmp(vol, "brake", len) == 0) return 0; /* the article's: the first */
  for (int i = 0, nb = 0; d && i < d->n; ++i) {
    if (pneu_comp_kind_of(d->c[i].type) != PNEU_COMP_BRAKE) continue;
    if (strlen(d->c[i].name) == len && strncmp(d->c[i].name, vol, len) == 0)
      return nb > 0 && nb < PNEU_MAX_BRAKES ? nb : -1; /* the first's is brake.channel */
    ++nb;
  }
  return -1;
}

const pneu_brake_params *pneu_brake_params_of(const pneu_params *p, const pneu_netlist_def *d,
                                              int k) {
  size_t off = offsetof(pneu_params, brake); /* without a brake component: the group */
  for (int i = 0, nb = 0; d && i < d->n; ++i) {
    const pneu_comp_type *t = pneu_comp_type_find(d->c[i].type);
    if (!t || t->kind != PNEU_COMP_BRAKE || nb++ != k) continue;
    if (!d->c[i].own && !pneu_comp_params_offset(t, d, i, &off)) off = offsetof(pneu_params, brake);
    if (d->c[i].own) return (const pneu_brake_params *)(const void *)&d->c[i].own_params;
    break;
  }
  return (const pneu_brake_params *)(const void *)((const char *)p + off);
}

size_t pneu_engine_brake_offset(const pneu_params *p) {
  return pneu_engine_kind_offset(p, PNEU_COMP_BRAKE, offsetof(pneu_params, brake));
}

const pneu_brake_params *pneu_engine_brake(const pneu_params *p) {
  return (const pneu_brake_params *)(const void *)((const char *)p +
                                                   pneu_engine_brake_offset(p));
}
