/**
 * @file netlist.h
 * Read-only description of a drive's netlist: which components the engine builds from a
 * parameter set, their key values, their ports and what each port is joined to. Meant for
 * drawing the circuit (`pneudrive graph`), listing it, or checking what a parameter file says;
 * the simulation does not need it. Stable API: functions are only ever added.
 *
 * Usage:
 *   pneu_netlist *nl; pneu_netlist_create(&nl, &params, &err);
 *   for (int i = 0; i < pneu_netlist_count(nl); ++i) {
 *     const char *type = pneu_netlist_type(nl, i), *name = pneu_netlist_name(nl, i);
 *     for (int k = 0; k < pneu_netlist_value_count(nl, i); ++k) {
 *       pneu_netlist_value v; pneu_netlist_get_value(nl, i, k, &v);  // v.key, v.value, v.unit
 *     }
 *     for (int k = 0; k < pneu_netlist_port_count(nl, i); ++k) {
 *       pneu_netlist_port pt; pneu_netlist_get_port(nl, i, k, &pt);  // pt.name, pt.kind
 *     }
 *   }
 *   for (int k = 0; k < pneu_netlist_link_count(nl); ++k) {
 *     pneu_netlist_link l; pneu_netlist_get_link(nl, k, &l);
 *     // component l.a's port l.a_port is joined to component l.b's port l.b_port
 *   }
 *   pneu_netlist_destroy(nl);
 *
 * Component types (pneu_netlist_type):
 *   "reservoir"      fixed pressure and temperature: every reservoir of the netlist (types
 *                    reservoir and atmosphere: the supply P_м (БПВ), a second supply, the
 *                    atmosphere, drawn as an exhaust), ports: gas
 *   "chamber"        a gas volume with a volume law (eqs. 12-16, 19)
 *                    ports: gas; wall (mech) if a body moves its wall
 *   "restriction"    a flow law between two gas ports at an opening (eqs. 12-16)
 *                    ports: a, b (gas; positive flow a -> b), open (signal; the opening source)
 *   "check_throttle" a throttle with a check valve (ДР1/ДР2): metered flow a -> b, nearly free
 *                    flow b -> a above a cracking pressure; ports as "restriction"
 *   "muffler"        a silencer (Г1-Г4): a restriction with its own parameters; ports as
 *                    "restriction"
 *   "line"           a face of a pneumatic line (the gas column between two of its cells,
 *                    which are chambers "NAME.i"): ports a, b (gas)
 *   "sensor_valve", "main_valve", "brake_valve"
 *                    the distributors Р1, Р2, Р3 (eqs. 17-19), "prop_valve" the proportional Р2:
 *                    port maps whose ports set the openings of the restrictions ("V2.supply",
 *                    pneu_netlist_source_info), following a command or a spool: ports: one per
 *                    port of the type (signal, to the openings it sets), and command (signal,
 *                    from the PLC) or spool (mech, from its spool body)
 *   "body"           a rigid body on one axis (carriage eq. 1, brake piston eq. 3, spools
 *                    eqs. 17-20): ports: x (mech), and face ports (gas) or piston ports (mech,
 *                    to chamber walls) for the pressures acting on its areas, drive (signal)
 *   "brake"          the brake cylinders ПЦ2/ПЦ3 (eqs. 2-3): ports: chamber (gas), pad (mech)
 *   "jet_sensor"     the jet sensor СА (nozzle areas follow x): ports nozzle1, nozzle2 (signal)
 *   "sensor"         the pressure sensor ДД
 *   "plc"            the logic controller ПЛК: ports: in (signal), out (signal), pilot,
 *                    pilot_release (signal: its pilot solenoid)
 * Each type has its look for drawing (pneu_netlist_get_look), from the engine's registry of
 * component types.
 * Port kinds: PNEU_NETLIST_PORT_GAS joins gas (pressure and flow), PNEU_NETLIST_PORT_MECH
 * joins bodies and walls (position and force), PNEU_NETLIST_PORT_SIGNAL carries a command,
 * an opening or a measurement. A port may be joined to several ports (a chamber's gas port
 * to all its restrictions); each link is listed once.
 * Values are SI (unit as a udunits2 string: "m", "m^3", "Pa", "kg", "N/m", "1").
 */
#ifndef PNEUDRIVE_NETLIST_H
#define PNEUDRIVE_NETLIST_H

#include "pneudrive/export.h"
#include "pneudrive/params.h"
#include "pneudrive/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/** What a port carries. */
typedef enum pneu_netlist_port_kind {
  PNEU_NETLIST_PORT_GAS = 0,   /**< pressure and mass flow */
  PNEU_NETLIST_PORT_MECH = 1,  /**< position and force */
  PNEU_NETLIST_PORT_SIGNAL = 2 /**< command, opening or measurement */
} pneu_netlist_port_kind;

/** One key value of a component, SI. */
typedef struct pneu_netlist_value {
  const char *key;  /**< e.g. "d", "xi", "volume", "mass" */
  double value;     /**< SI value */
  const char *unit; /**< udunits2 unit string, "1" if dimensionless */
} pneu_netlist_value;

/** One port of a component. */
typedef struct pneu_netlist_port {
  const char *name;            /**< e.g. "gas", "a", "b", "open", "x" */
  pneu_netlist_port_kind kind; /**< what it carries */
} pneu_netlist_port;

/** One connection: component a's port a_port joined to component b's port b_port. */
typedef struct pneu_netlist_link {
  int a, a_port; /**< component index, port index within it */
  int b, b_port; /**< component index, port index within it */
} pneu_netlist_link;

typedef struct pneu_netlist pneu_netlist; /**< opaque description */

/** Describe the netlist the engine builds for parameters p (validated first). */
PNEU_API pneu_status pneu_netlist_create(pneu_netlist **out, const pneu_params *p, pneu_error *err);

/** Destroy (NULL is fine). */
PNEU_API void pneu_netlist_destroy(pneu_netlist *nl);

/** Number of components. */
PNEU_API int pneu_netlist_count(const pneu_netlist *nl);

/** Index of the component called name, -1 if none. */
PNEU_API int pneu_netlist_find(const pneu_netlist *nl, const char *name);

/** Type of component i (see the list above); NULL if i is out of range. */
PNEU_API const char *pneu_netlist_type(const pneu_netlist *nl, int i);

/** Name of component i, unique in the netlist, e.g. "P1", "supply", "carriage". */
PNEU_API const char *pneu_netlist_name(const pneu_netlist *nl, int i);

/** Human label of component i with the article's mark, e.g. "ПЦ1 chamber 1, P1 (eq. 12)". */
PNEU_API const char *pneu_netlist_label(const pneu_netlist *nl, int i);

/** Number of key values of component i (0 if out of range). */
PNEU_API int pneu_netlist_value_count(const pneu_netlist *nl, int i);

/** Key value k of component i; PNEU_EINVAL (pneu_status) if out of range. */
PNEU_API pneu_status pneu_netlist_get_value(const pneu_netlist *nl, int i, int k, pneu_netlist_value *out);

/** Number of ports of component i (0 if out of range). */
PNEU_API int pneu_netlist_port_count(const pneu_netlist *nl, int i);

/** Port k of component i; PNEU_EINVAL if out of range. */
PNEU_API pneu_status pneu_netlist_get_port(const pneu_netlist *nl, int i, int k, pneu_netlist_port *out);

/** How a component is drawn (`pneudrive graph`), from its type's descriptor in the engine's
 * registry of component types: a new type brings its own look. The strings are Graphviz's
 * vocabulary; "" means none. */
typedef struct pneu_netlist_look {
  const char *shape;  /**< node shape, e.g. "box", "none", "circle" */
  const char *style;  /**< node style, e.g. "rounded,filled" */
  const char *fill;   /**< fill colour, e.g. "#e8f1fc" */
  const char *symbol; /**< ISO 1219-ish glyph drawn above the name */
  const char *glyph;  /**< the glyph of its row in a legend */
  const char *legend; /**< what a legend says, e.g. "muffler (silencer)" */
  int flip;           /**< 1: drawn upside down (an exhaust to atmosphere) */
} pneu_netlist_look;

/** The look of component i; NULL if i is out of range. */
PNEU_API const pneu_netlist_look *pneu_netlist_get_look(const pneu_netlist *nl, int i);

/** One port of a part type that sets openings (a distributor, the jet sensor, the PLC), from
 * the engine's registry: a restriction's "open": "PART.PORT" names it on a component PART of
 * that type. */
typedef struct pneu_netlist_source {
  const char *type;    /**< the part's netlist type, e.g. "main_valve" */
  const char *port;    /**< the port, e.g. "supply" */
  const char *label;   /**< what a restriction on it is, e.g. "Р2 port: supply -> chamber 1" */
  const char *article; /**< the article's name of the part ("R2"; "" if the article's drive has
                            none of the type): a netlist that declares no part of the type has
                            it under this name (data: data/netlist/NAME.json, docs/model.md §10) */
  const char *part;    /**< what the part is, e.g. "Р2 main distributor (eq. 18)" */
} pneu_netlist_source;

/** Port i (0, 1, ...) of the part types, in the registry's order: 1 and *out, 0 past the last. */
PNEU_API int pneu_netlist_source_info(int i, pneu_netlist_source *out);

/** Number of links. */
PNEU_API int pneu_netlist_link_count(const pneu_netlist *nl);

/** Link k; PNEU_EINVAL if out of range. */
PNEU_API pneu_status pneu_netlist_get_link(const pneu_netlist *nl, int k, pneu_netlist_link *out);

#ifdef __cplusplus
}
#endif
#endif
