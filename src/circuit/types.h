/*
 * The registry of component types (issue 23, item 2): one descriptor per type, which every
 * consumer iterates instead of comparing type names (the builder and its checks, the circuit's
 * layout, the lines, the loader's locations, the "known types" message). A type's equations
 * live in its own file (restriction.c, checkvalve.c, line.c) behind its pneu_edge_ops; its
 * descriptor says what kind of component it is and where its parameter group is.
 */
#ifndef PNEU_CIRCUIT_TYPES_H
#define PNEU_CIRCUIT_TYPES_H

#include <stddef.h>

#include "circuit/netlist.h"
#include "circuit/parts.h"
#include "pneudrive/export.h"
#include "pneudrive/netlist.h"
#include "pneudrive/status.h"

/** What a component is to the engine. */
typedef enum pneu_comp_kind {
  PNEU_COMP_CHAMBER = 0, /* a gas volume: a node with a volume law */
  PNEU_COMP_EDGE = 1,    /* a restriction-like part between two gas ports (pneu_edge_ops) */
  PNEU_COMP_LINE = 2,    /* a pneumatic line: cells (chambers) and faces (edges), line.c */
  PNEU_COMP_BODY = 3,    /* a body, eq. (1): the first is the carriage, up to PNEU_MAX_BODIES */
  PNEU_COMP_BRAKE = 4,   /* the brake cylinders ПЦ2/ПЦ3, eqs. (2)-(3) */
  PNEU_COMP_PART = 5,    /* a part: with a descriptor (.part), one that sets openings (a
                            distributor, the jet sensor, the PLC, the pressure sensor ДД:
                            parts.h), written in a netlist or added under the article's name;
                            without (none is built in), one that is only described and drawn */
  PNEU_COMP_RESERVOIR = 6, /* a node of fixed pressure and temperature (reservoir.c) */
  PNEU_COMP_SIGNAL = 7     /* a source of named signals: a sensor, a step controller (its
                              .signal ops, signals.h); no gas ports of its own */
} pneu_comp_kind;

/** A component type of the netlist. */
typedef struct pneu_comp_type {
  const char *name;         /* the netlist's "type" */
  pneu_comp_kind kind;
  const pneu_edge_ops *ops; /* edges and lines: flow, partials, indicator, switch name */
  size_t params_size;       /* sizeof its parameter group (0: none) */
  const char *group_prefix; /* its default group: prefix + the component's name ("valve.");
                               NULL: the component's name itself */
  const char *first_key;    /* the key that opens its group in the table ("law", "mass"): the
                               group's offset in pneu_params is that key's */
  pneu_netlist_look look;   /* how it is drawn (pneu_netlist_get_look) */
  pneu_netlist_look alt;    /* its other look, if any (shape ""): a chamber whose wall a body
                               moves, a reservoir below the source pressure (an exhaust) */
  const char *out_port;     /* a part that sets openings: its port to them ("ports", "out") */
  const pneu_param_info *frag; /* the parameters an instance carries (inline "params"): keys
                                  relative to it, offsets in its struct (NULL: none) */
  const size_t *nfrag;         /* their number */
  int ambient;                 /* a reservoir type: 1 if its instance is the drive's ambient
                                  (the atmosphere the spool faces, the gauge pressures and the
                                  exhausts refer to; at most one per netlist) */
  /* An instance's own parameters start from these (NULL: the fragment's defaults): values
   * that follow the drive-wide ones (a reservoir's p and T: gas.p_supply or gas.p_atm,
   * gas.T_supply). own is the type's parameter struct. */
  void (*own_defaults)(const struct pneu_comp_type *t, const pneu_params *p, void *own);
  const pneu_part_desc *part;  /* a part that sets openings: its ports (parts.h), else NULL */
  const struct pneu_signal_ops *signal; /* a type that sources or reads named signals: its
                                           outputs, inputs, indicators (signals.h), else NULL */
} pneu_comp_type;

/**
 * Add a component type to the registry (the engine's extension interface, docs/extending.md):
 * from then on every consumer that iterates the registry knows it (the loader and its "known"
 * list, params, --set netlist.NAME.KEY, the builder, graph, describe, the FMU's parameters and
 * indicators). t must live as long as the program (a static descriptor); its name must be new
 * and fit pneu_component_def.type, its parameter struct pneu_own_params, and an edge needs
 * ops->flow, a part's spool factor a spool it declares. PNEU_OK, PNEU_EKEY (name taken),
 * PNEU_ELIMIT (16 registered), PNEU_EINVAL. Not
 * thread-safe: register before any netlist is loaded (a constructor of the type's file).
 */
PNEU_LAYER_API pneu_status pneu_comp_type_register(const pneu_comp_type *t);

/** The descriptor of the netlist type name (a part with ports included), NULL if none. */
const pneu_comp_type *pneu_comp_type_find(const char *name);
/** The descriptor of type name, the engine's parts included (descriptions), NULL if none. */
const pneu_comp_type *pneu_comp_type_describe(const char *name);
/** The kind of type name, -1 if it is no type. */
int pneu_comp_kind_of(const char *name);
/** The types, for listing: i = 0 .. count - 1. */
int pneu_comp_type_count(void);
const pneu_comp_type *pneu_comp_type_at(int i);
/** The names of the types a netlist may hold (not the engine's parts), ", "-separated, into
 * buf (size n); returns buf. */
const char *pneu_comp_type_names(char *buf, size_t n);
/** The names of the types whose instances carry their own parameters (a fragment), ", "-
 * separated, into buf (size n); returns buf. */
const char *pneu_comp_own_types(char *buf, size_t n);
/** A component's parameter group into buf (size n): its "params", else the type's default;
 * returns buf. */
const char *pneu_comp_group(const pneu_comp_type *t, const pneu_component_def *c, char *buf,
                            size_t n);
/** 1 if a key of the drive's table starts with prefix "." (a section or group of it). */
int pneu_param_find_prefix(const char *prefix);
/** 1 if group ("valve.muffler1", "line.feed") is a fixed field of pneu_params that only old
 * files use for one instance (params.c): convert writes its users' parameters inline. */
int pneu_param_group_compat(const char *group);
/** The offset in pneu_params of group (of type t): 1 and *off if the group is in the table. */
int pneu_comp_group_offset(const pneu_comp_type *t, const char *group, size_t *off);

/** Its fragment's entry for key (relative to the instance), NULL if none. */
const pneu_param_info *pneu_comp_frag_find(const pneu_comp_type *t, const char *key);
/** The fragment's keys, ", "-separated, into buf (size n); returns buf. */
const char *pneu_comp_frag_keys(const pneu_comp_type *t, char *buf, size_t n);
/** Component i of p->netlist gets own parameters (own = 1): from src (its group in p, size
 * t->params_size) or, src NULL, the fragment's defaults (the type's own_defaults if any). */
void pneu_comp_own_init(const pneu_comp_type *t, pneu_params *p, int i, const void *src);
/** Entry f of component i's fragment as an entry of the drive's table: *out with key (buf,
 * size n: "netlist.NAME.<via>KEY", via "params." or "") and offset in pneu_params. */
void pneu_comp_own_info(const pneu_params *p, int i, const pneu_param_info *f, const char *via,
                        char *buf, size_t n, pneu_param_info *out);
/** The first component of kind (pneu_comp_kind) in d if it carries its own parameters; NULL if
 * it does not or there is none (body.c). */
const pneu_component_def *pneu_comp_own_of_kind(const pneu_netlist_def *d, int kind);
/** The offset in pneu_params of the parameters of d's first component of kind (its own, else
 * its group's); off (the article's group) if d has none (body.c). */
size_t pneu_engine_kind_offset(const pneu_params *p, int kind, size_t off);
/** The offset in pneu_params of the engine's body's parameters: the netlist's body's own, else
 * its group carriage.* (body.c); the engine reads them there, nothing is copied. */
size_t pneu_engine_body_offset(const pneu_params *p);
/** The same for the brake: its own, else brake.* (brake.c). */
size_t pneu_engine_brake_offset(const pneu_params *p);
/** The parameters of the engine's body: the netlist's body's own, else carriage.* (body.c). */
const pneu_carriage_params *pneu_engine_body(const pneu_params *p);
/** The parameters of the engine's brake: the netlist's brake's own, else brake.* (brake.c). */
const pneu_brake_params *pneu_engine_brake(const pneu_params *p);
/**
 * carriage.KEY and brake.KEY, the groups of the article's body and brake (the table's group of
 * a body or brake type), as the old file's name of the netlist's instances (types.c). -1 if key
 * is no such key or its group is read (by a component that names it, or by the article's body
 * or brake that the engine adds to a netlist without one): the table's field is the one. Else
 * the number of instances of that type, all carrying their own parameters: 1, *inst its index
 * and *rest KEY (the key stands for that instance's), or more (no one instance: an error).
 * Likewise PREFIX.NAME.KEY (valve.supply.d, line.feed.length), the table's group of the
 * component NAME of a type with a group prefix, when NAME carries its own parameters and no
 * component reads the group: 1, *inst NAME's index, *rest KEY.
 */
int pneu_param_alias(const pneu_params *p, const char *key, int *inst, const char **rest);
/** Its own parameters (if c->own) in their ranges, whole where a fragment's entry says so;
 * else an error naming netlist.NAME.params.KEY. */
pneu_status pneu_comp_own_check(const pneu_comp_type *t, const pneu_component_def *c,
                                pneu_error *err);
/** The offset in pneu_params of component i's parameters (of d = &p->netlist): its own, else
 * its group's; 1 if it has them. */
int pneu_comp_params_offset(const pneu_comp_type *t, const pneu_netlist_def *d, int i,
                            size_t *off);

/** The component of d that key (netlist.NAME.KEY or netlist.NAME.params.KEY) names: its index
 * and, in *rest (may be NULL), KEY; -1 if key names none. */
int pneu_comp_instance_of(const pneu_netlist_def *d, const char *key, const char **rest);

#endif
