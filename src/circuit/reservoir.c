/*
 * Component types "reservoir" and "atmosphere": a node of the gas network at a fixed absolute
 * pressure p and temperature T (no state, no ports of its own: restrictions and lines join it
 * by its name). Any number of reservoirs, at any pressure and temperature; the atmosphere is
 * the one reservoir that is the drive's ambient: the pressure the gauge values, the jet
 * sensor's ДД (P4 - p_a), the brake's engagement and the pilot-operated spool's face refer to,
 * and the exhaust the outputs G2 count into (circuit.c). At most one atmosphere per netlist.
 *
 * Parameters: an instance without "params" takes the drive's values when the circuit is built,
 *     reservoir:   p = gas.p_supply, T = gas.T_supply     (the БПВ supply P_м, T_м)
 *     atmosphere:  p = gas.p_atm,    T = gas.T_supply     (gas from the atmosphere at T_м)
 * so --set gas.p_supply=... moves the article's supply. Its own "params": {"p": "3 bar",
 * "T": "320 K"} override them; a key the object leaves out takes the drive's value as loaded
 * (own_defaults).
 *
 * A flow's temperature-drop factor (the quadratic law's (pd/pu)^((k-1)/(2k)), src/gas/flow.c)
 * is the ratio of the ports' σ = (p/p_м)^((k-1)/(2k)): a reservoir's σ is that of its pressure
 * whatever its temperature (its temperature is the upstream T_u of the gas leaving it, and,
 * with the energy balance, the enthalpy it carries).
 *
 * The compatibility rule (pneu_netlist_compat): before reservoirs were components the engine
 * had two built-in ones, the article's supply and atmosphere. A netlist that joins a port to a
 * reservoir of the article's netlists (data/netlist/NAME.json, pneu_netlist_article: their names
 * and types are data) without declaring a component of that name gets it, first in the
 * netlist, as the article's netlist declares it (an atmosphere only if the netlist declares
 * none of its own), so files written before keep loading with the same results, and
 * `pneudrive convert` writes them out. This file knows no reservoir by name.
 */
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <string.h>

#include "circuit/circuit.h"
#include "circuit/frag.h"
#include "circuit/types.h"

_Static_assert(sizeof(pneu_reservoir) <= sizeof(((pneu_own_params *)0)->raw),
               "a reservoir's parameters fit an instance's own parameters");

/* p: an absolute pressure ("<number> <unit> gauge" adds gas.p_atm), T: a temperature */
#define ROW_P(def, lo, hi, sym, src, desc)                                                   \
  {"p", PNEU_PARAM_REAL, offsetof(pneu_reservoir, p), def, lo, hi, 0, "Pa", sym, "(12)-(16)", \
   src, desc, NULL, PNEU_PARAM_GAUGE_OK, NULL}
#define ROW_T(desc)                                                                          \
  PNEU_ROW_REAL("T", offsetof(pneu_reservoir, T), 293, 200, 400, 0, "K", "T_м", "(12)",       \
                "listing", desc)

/* The defaults are the drive-wide defaults (gas.p_supply, gas.p_atm, gas.T_supply), which an
 * instance without its own values follows; the ranges are wider than the supply's. */
const pneu_param_info pneu_reservoir_frag[] = {
    ROW_P(6e5, 1e3, 1e7, "p_м", "corrected",
          "absolute pressure of the reservoir (without params: gas.p_supply)"),
    ROW_T("temperature of the gas leaving the reservoir (without params: gas.T_supply)")};
const size_t pneu_reservoir_nfrag = sizeof pneu_reservoir_frag / sizeof pneu_reservoir_frag[0];
const pneu_param_info pneu_atmosphere_frag[] = {
    ROW_P(101325, 5e4, 1.2e5, "p_a", "listing",
          "absolute pressure of the ambient atmosphere (without params: gas.p_atm)"),
    ROW_T("temperature of the gas drawn in from the atmosphere (without params: gas.T_supply)")};
const size_t pneu_atmosphere_nfrag = sizeof pneu_atmosphere_frag / sizeof pneu_atmosphere_frag[0];

/* The drive's values: gas.p_atm for the ambient, gas.p_supply for any other; gas.T_supply. */
static pneu_reservoir drive_values(const pneu_comp_type *t, const pneu_params *p) {
  return (pneu_reservoir){.p = t->ambient ? p->gas.p_atm : p->gas.p_supply,
                          .T = p->gas.T_supply};
}

void pneu_reservoir_own_defaults(const pneu_comp_type *t, const pneu_params *p, void *own) {
  const pneu_reservoir r = drive_values(t, p);
  memcpy(own, &r, sizeof r);
}

pneu_reservoir pneu_reservoir_of(const pneu_params *p, const pneu_component_def *c) {
  const pneu_comp_type *t = pneu_comp_type_find(c->type);
  if (!t || t->kind != PNEU_COMP_RESERVOIR) return (pneu_reservoir){0};
  if (!c->own) return drive_values(t, p);
  pneu_reservoir r;
  memcpy(&r, &c->own_params, sizeof r);
  return r;
}

double pneu_reservoir_sigma(const pneu_gas *gas, double p) {
  return pow(p / gas->p_supply, (gas->k - 1.0) / (2.0 * gas->k));
}

int pneu_netlist_ambient(const pneu_netlist_def *d) {
  for (int i = 0; i < d->n; ++i) {
    const pneu_comp_type *t = pneu_comp_type_find(d->c[i].type);
    if (t && t->kind == PNEU_COMP_RESERVOIR && t->ambient) return i;
  }
  return -1;
}

/* ---- the compatibility rule ---------------------------------------------------------------- */

/* The article's reservoirs, in the order of its netlist (pneu_netlist_article: the program
 * level's; every variant declares the same, tests/test_reservoirs.c): pointers to their
 * definitions into out (at most max); returns how many. */
static int article_reservoirs(const pneu_component_def **out, int max) {
  const pneu_netlist_def *a = pneu_netlist_article(PNEU_LEVEL_PROGRAM, 0);
  int n = 0;
  for (int i = 0; a && i < a->n && n < max; ++i)
    if (pneu_comp_kind_of(a->c[i].type) == PNEU_COMP_RESERVOIR) out[n++] = &a->c[i];
  return n;
}

/* 1 if a gas port of d joins name. */
static int joined(const pneu_netlist_def *d, const char *name) {
  for (int i = 0; i < d->n; ++i)
    if (strcmp(d->c[i].a, name) == 0 || strcmp(d->c[i].b, name) == 0) return 1;
  return 0;
}

/* 1 if the rule adds the article's reservoir r to d: a port joins its name, no component has
 * it (and, for the atmosphere, d declares none). */
static int wanted(const pneu_netlist_def *d, const pneu_component_def *r) {
  const pneu_comp_type *t = pneu_comp_type_find(r->type);
  return t && joined(d, r->name) && pneu_net_def_find(d, r->name) < 0 &&
         !(t->ambient && pneu_netlist_ambient(d) >= 0);
}

int pneu_netlist_compat_count(const pneu_netlist_def *d) {
  const pneu_component_def *r[PNEU_NET_MAX_RESERVOIRS];
  const int nr = article_reservoirs(r, PNEU_NET_MAX_RESERVOIRS);
  int n = 0;
  for (int k = 0; k < nr; ++k) n += wanted(d, r[k]);
  return n;
}

int pneu_netlist_compat(pneu_netlist_def *d) {
  const pneu_component_def *r[PNEU_NET_MAX_RESERVOIRS];
  const int nr = article_reservoirs(r, PNEU_NET_MAX_RESERVOIRS);
  int want[PNEU_NET_MAX_RESERVOIRS], add = 0;
  for (int k = 0; k < nr; ++k) add += want[k] = wanted(d, r[k]);
  if (add == 0) return 0;
  if (d->n + add > PNEU_NETLIST_MAX) return -1;
  memmove(&d->c[add], &d->c[0], (size_t)d->n * sizeof d->c[0]);
  for (int k = 0, m = 0; k < nr; ++k)
    if (want[k]) d->c[m++] = *r[k]; /* as the article's netlist declares it */
  d->n += add;
  return add;
}
