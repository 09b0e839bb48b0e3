/*
 * Opening sources (sources.c): a restriction's "open" resolved to the port of a part of the
 * netlist (parts.h), the parts a netlist has (its own and the article's added implicitly), and
 * the checks of a part component.
 */
#ifndef PNEU_CIRCUIT_SOURCES_H
#define PNEU_CIRCUIT_SOURCES_H

#include <stddef.h>

#include "circuit/circuit.h"

struct pneu_comp_type;

/** A part of a netlist: its name, its type (with a part descriptor) and its index in the
 * netlist (-1: added implicitly under the article's name). */
typedef struct pneu_part_ref {
  const char *name;
  const struct pneu_comp_type *type;
  int index;
} pneu_part_ref;

/** The parts of netlist d at p's level and strategy into out (at most max): its components of
 * a part type in their order, then the article's parts of every type d declares none of (and
 * whose name d does not use), in the registry's order. Returns their number. */
int pneu_parts_list(const pneu_params *p, const pneu_netlist_def *d, pneu_part_ref *out,
                    int max);

/** Append to d the article's parts it would get implicitly at level and strategy (proportional:
 * afe, profile), as components {name, type}: the reference netlists, `pneudrive convert`. */
void pneu_parts_implicit_add(int level, int proportional, pneu_netlist_def *d);

/** Remove d's part components (the gas network, bodies and brake stay, in their order). */
void pneu_parts_strip(pneu_netlist_def *d);

/** 1 if every part component of d is one d would get implicitly at p's level and strategy (the
 * article's name and its type, no ports naming its spools' faces): d is the same drive without
 * them. */
int pneu_parts_as_implicit(const pneu_params *p, const pneu_netlist_def *d);

/** The circuit's spools (pneu_circuit.spool_def, nspools), for the openings that follow them. */
typedef struct pneu_spools {
  const pneu_spool_def *def;
  int n;
} pneu_spools;

/** The opening source called name ("open", "shut" or "PART.PORT", a port of a part of d) for a
 * restriction whose parameter group is at r_off in p (the jet nozzles' tables are over its
 * nominal area), at p's level and brake type; a spool's position is a state of L, the spool one
 * of sp (NULL, for a check: the states -1); via: the parts and spools that set it (names living
 * as long as d and sp, or static). 1 if known; else 0 and why (size nwhy) says what is wrong, with the known
 * sources of d. */
int pneu_open_source(const pneu_params *p, const pneu_layout *L, const pneu_spools *sp,
                     const pneu_netlist_def *d, const char *name, size_t r_off, pneu_opening_src *o, const char *via[2],
                     char *why, size_t nwhy);

/** Check part component i of d (a type with a part descriptor): no gas ports or volume, its
 * level and strategy, one controller. 1 if fine; else 0, why "netlist.NAME...: ..." and *port
 * where to locate it (0 a, 1 b, 2 open/volume/params, -1 the component). */
int pneu_part_check(const pneu_params *p, const pneu_netlist_def *d, int i, char *why, size_t n,
                    int *port);

#endif
