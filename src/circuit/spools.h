/*
 * The circuit level's spools, declared by the parts that own them (parts.h, spools.c): each
 * spool's drive, parameters and names, and the list of a netlist's spools.
 */
#ifndef PNEU_CIRCUIT_SPOOLS_H
#define PNEU_CIRCUIT_SPOOLS_H

#include <stddef.h>

#include "circuit/netlist.h"
#include "circuit/parts.h"
#include "control/plc.h"
#include "pneudrive/params.h"

/** A spool of the circuit: one a part of its netlist declares (parts.h, spools.c). */
typedef struct pneu_spool_def {
  const char *part;             /* the owner's component name (lives as long as the netlist) */
  const pneu_part_spool *decl;  /* its declaration in the owner's type */
  const char *who;              /* instance name "PART.NAME": events, description, via */
  const char *xs, *vs;          /* state names (xsN, vsN for a standard column's, else
                                   "xs_PART.NAME") */
  size_t params_off;            /* offsetof(pneu_params, its pneu_spool_params) */
  pneu_spool_drive drive;       /* ELECTRIC: F_em·command; PRESSURE: area·(p_pos - p_neg) */
  pneu_plc_output command;      /* ELECTRIC: the PLC command energising it */
  const char *face[2];          /* PRESSURE: the node names on its faces (+, -); NULL: the
                                   atmosphere */
  int column;                   /* its standard column PNEU_COL_XS1 + k, -1 none */
} pneu_spool_def;

/** The names of a spool (pneu_spool_def's who, xs, vs point here). */
typedef struct pneu_spool_names {
  char who[PNEU_NETLIST_NAME + 24], xs[PNEU_NETLIST_NAME + 28], vs[PNEU_NETLIST_NAME + 28];
} pneu_spool_names;

/** The spools of netlist d at p's level (circuit level: every spool each of its parts
 * declares; none at the program level) into out (at most max), names into names: the ones of
 * a standard column first, in column order (the first part that has a column takes it), then
 * the others in the order of the parts (spools.c). Returns their number, which may exceed max
 * (the check's bound). */
int pneu_spools_list(const pneu_params *p, const pneu_netlist_def *d, pneu_spool_def *out,
                     pneu_spool_names *names, int max);
/** 1 if a spool of d at p's level takes a face by role `role` (pneu_role; -1: the atmosphere),
 * no port of its part naming that face. */
int pneu_spools_need_role(const pneu_params *p, const pneu_netlist_def *d, int role);

#endif
