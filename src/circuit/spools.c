/*
 * The spools of a circuit (eqs. 17-20): each part of the netlist declares the spools it owns in
 * its type's descriptor (parts.h: the distributors Р1-Р3 and Р2's drain device, distributor.c),
 * with its parameter group, its drive (electric by a PLC command, or pressure on its faces) and
 * the chambers on its faces: the ones the part's ports a, b name, or by default the chambers of
 * the roles the declaration gives. Nothing here knows a part or a chamber by name.
 *
 * Names: a spool that fills a standard trace column (xs1_m ... xs4_m, pneudrive/trace.h) takes
 * its standard states xsN, vsN, the first part of the netlist that has that column; any other
 * is "xs_PART.NAME", "vs_PART.NAME". So the article's drive keeps its columns and FMI names
 * whatever its parts are called, and a second distributor gets states of its own.
 */
#include <stdio.h>
#include <string.h>

#include "circuit/circuit.h"
#include "circuit/sources.h"
#include "circuit/types.h"

/* A spool before ordering: its part and its declaration. */
typedef struct found {
  const pneu_part_ref *part;
  const pneu_part_spool *decl;
} found;

/* 1 if face f of spool s of part r is taken by its role (no port names it). */
static int by_role(const pneu_netlist_def *d, const pneu_part_ref *r, const pneu_part_spool *s,
                   int f) {
  const int port = s->face_port[f];
  return s->drive == PNEU_SPOOL_PRESSURE &&
         !(port >= 0 && r->index >= 0 && (port ? d->c[r->index].b : d->c[r->index].a)[0]);
}

/* The node on face f of spool s of part r: the part's port, else its role's chamber, else the
 * atmosphere (NULL). */
static const char *face_of(const pneu_params *p, const pneu_netlist_def *d,
                           const pneu_part_ref *r, const pneu_part_spool *s, int f) {
  if (!by_role(d, r, s, f)) return s->face_port[f] ? d->c[r->index].b : d->c[r->index].a;
  if (s->face_role[f] < 0) return NULL;
  const int i = pneu_role_chamber(p, d, (pneu_role)s->face_role[f]);
  return i >= 0 ? d->c[i].name : NULL;
}

static void fill(const pneu_params *p, const pneu_netlist_def *d, const found *f, int column,
                 pneu_spool_def *out, pneu_spool_names *nm) {
  const pneu_part_spool *s = f->decl;
  *out = (pneu_spool_def){.part = f->part->name, .decl = s, .params_off = s->params_off,
                          .drive = s->drive, .command = s->command, .column = column};
  for (int k = 0; k < 2; ++k)
    out->face[k] = s->drive == PNEU_SPOOL_PRESSURE ? face_of(p, d, f->part, s, k) : NULL;
  if (!nm) return;
  snprintf(nm->who, sizeof nm->who, "%s.%s", f->part->name, s->name);
  if (column >= 0) {
    snprintf(nm->xs, sizeof nm->xs, "xs%d", column - PNEU_COL_XS1 + 1);
    snprintf(nm->vs, sizeof nm->vs, "vs%d", column - PNEU_COL_XS1 + 1);
  } else {
    snprintf(nm->xs, sizeof nm->xs, "xs_%s", nm->who);
    snprintf(nm->vs, sizeof nm->vs, "vs_%s", nm->who);
  }
  out->who = nm->who;
  out->xs = nm->xs;
  out->vs = nm->vs;
}

int pneu_spools_list(const pneu_params *p, const pneu_netlist_def *d, pneu_spool_def *out,
                     pneu_spool_names *names, int max) {
  if (p->control.level != PNEU_LEVEL_CIRCUIT) return 0;
  pneu_part_ref parts[PNEU_NETLIST_MAX];
  const int nparts = pneu_parts_list(p, d, parts, PNEU_NETLIST_MAX);
  found all[2 * PNEU_NETLIST_MAX];
  int n = 0;
  for (int i = 0; i < nparts; ++i)
    for (const pneu_part_spool *s = parts[i].type->part->spools; s && s->name; ++s)
      if (n < (int)(sizeof all / sizeof all[0])) all[n++] = (found){&parts[i], s};
  int std[PNEU_STD_SPOOLS]; /* the spool that takes each standard column */
  for (int k = 0; k < PNEU_STD_SPOOLS; ++k) {
    std[k] = -1;
    for (int j = 0; j < n && std[k] < 0; ++j)
      if (all[j].decl->column == PNEU_COL_XS1 + k) std[k] = j;
  }
  int m = 0;
  for (int k = 0; k < PNEU_STD_SPOOLS; ++k)
    if (std[k] >= 0) {
      if (m < max) fill(p, d, &all[std[k]], PNEU_COL_XS1 + k, &out[m], names ? &names[m] : NULL);
      ++m;
    }
  for (int j = 0; j < n; ++j) {
    int taken = 0;
    for (int k = 0; k < PNEU_STD_SPOOLS; ++k) taken |= std[k] == j;
    if (taken) continue;
    if (m < max) fill(p, d, &all[j], -1, &out[m], names ? &names[m] : NULL);
    ++m;
  }
  return m;
}

int pneu_spools_need_role(const pneu_params *p, const pneu_netlist_def *d, int role) {
  if (p->control.level != PNEU_LEVEL_CIRCUIT) return 0;
  pneu_part_ref parts[PNEU_NETLIST_MAX];
  const int nparts = pneu_parts_list(p, d, parts, PNEU_NETLIST_MAX);
  for (int i = 0; i < nparts; ++i)
    for (const pneu_part_spool *s = parts[i].type->part->spools; s && s->name; ++s)
      for (int f = 0; f < 2; ++f)
        if (s->face_role[f] == role && by_role(d, &parts[i], s, f)) return 1;
  return 0;
}
