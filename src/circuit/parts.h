/*
 * Parts that set openings (issue 23, item 3): the distributors Р1-Р3 with their spools
 * (distributor.c), the proportional Р2 (propvalve.c), the jet sensor СА with its nozzle area
 * tables (jetsensor.c) and the PLC's pilot solenoid (controller.c). Each is a type of the
 * registry (types.h, kind PNEU_COMP_PART, .part): a netlist declares one as a component
 * ({"name": "V2", "type": "main_valve"}) and a restriction's "open": "V2.supply" names its
 * port. The descriptor lists the ports and how each port's opening factor is computed: at the
 * program level (a PLC command, the proportional spool, a nozzle table) and at the circuit
 * level (a spool position). The resolver (sources.c) finds the component by name and asks its
 * type for the port; it knows no part by name.
 *
 * Compatibility: a netlist that declares no part of a type gets the article's part of that
 * type, under the name the article's netlist gives it (data: data/netlist/NAME.json, sources.c),
 * so every old file reads as before; `pneudrive convert` writes them out.
 */
#ifndef PNEU_CIRCUIT_PARTS_H
#define PNEU_CIRCUIT_PARTS_H

#include <stddef.h>

#include "control/plc.h"
#include "pneudrive/params.h"

/** What one factor of a port's opening follows. */
typedef enum pneu_port_factor_kind {
  PNEU_PF_NONE = 0,  /* no factor (the list ends; the first one: the port is shut) */
  PNEU_PF_ONE,       /* constant 1 */
  PNEU_PF_PLC,       /* the PLC command arg (pneu_plc_output), 0/1 */
  PNEU_PF_SPOOL,     /* the position of the part's own spool arg (its index in the part's
                        spools) over its stroke */
  PNEU_PF_TABLE,     /* the jet sensor's area table arg (1, 2) over the restriction's area */
  PNEU_PF_PROP,      /* the proportional spool u: a(u), invert: a(-u) (propvalve.c) */
  PNEU_PF_VALVE,     /* a directional valve's flow path arg (dirvalve.c): its spool's opening */
  PNEU_PF_LIFT,      /* a pressure-switched path arg (lift.h: regulator.c, quickexhaust.c) */
  PNEU_PF_SIGNAL     /* the named signal the part's input arg is bound to (its component's "in";
                        the type's signal ops' inputs[arg]), clamped to 0 .. 1 (signals.h) */
} pneu_port_factor_kind;

/** Who sets a factor, for the description and the stepper's command names. */
typedef enum pneu_port_via {
  PNEU_VIA_SELF = 0, /* the part itself */
  PNEU_VIA_PLC,      /* the netlist's controller (the part of role PNEU_PART_CONTROLLER) */
  PNEU_VIA_SPOOL     /* the spool body of the factor ("R2.drain_spool": PART.SPOOL) */
} pneu_port_via;

/** One factor: s, or 1 - s with invert. */
typedef struct pneu_port_factor {
  pneu_port_factor_kind kind;
  int arg, invert;
  pneu_port_via via;
} pneu_port_factor;

/** A port of a part: the opening it gives a restriction, the product of up to two factors. */
typedef struct pneu_part_port {
  const char *name;               /* "supply": a restriction's "open": "PART.supply" */
  pneu_port_factor program[2];    /* control.level program */
  pneu_port_factor circuit[2];    /* control.level circuit */
  int brake_flips;                /* the spring-applied brake vents where the pressure-applied
                                     one fills: each factor inverted (Р3, eq. 19) */
  const char *label;              /* what a restriction on it is, for the description */
} pneu_part_port;

/** What a part is to the description (describe.c) and the resolver. */
typedef enum pneu_part_role {
  PNEU_PART_DISTRIBUTOR = 0, /* a port map moved by the PLC's command or by its spool */
  PNEU_PART_JET_SENSOR,      /* nozzle areas following the carriage */
  PNEU_PART_CONTROLLER,      /* the PLC: its commands, its pilot solenoid */
  PNEU_PART_VALVE,           /* a directional valve switched by its own actuators (dirvalve.c) */
  PNEU_PART_PRESSURE_SENSOR  /* the ДД: reads the chambers its ports a and b name (the PLC's
                                inputs at the circuit level); sets no opening */
} pneu_part_role;

/** What drives a spool, eqs. (17)-(20). */
typedef enum pneu_spool_drive {
  PNEU_SPOOL_ELECTRIC = 0, /* electromagnet / stepper force F_эм while a PLC command is on */
  PNEU_SPOOL_PRESSURE = 1  /* a pressure difference on its end-face area S_p */
} pneu_spool_drive;

/** A spool a part owns (circuit level, eqs. 17-20): a body between rigid stops at 0 and its
 * stroke, whose position over its stroke opens the part's ports (PNEU_PF_SPOOL, arg: its
 * index in the part's list). Each part of the netlist has its own (circuit.c, spools.c). */
typedef struct pneu_part_spool {
  const char *name;        /* within the part ("spool", "drain_spool"); NULL ends the list. The
                              instance is "PART.NAME" (events, description, FMI "xs_PART.NAME") */
  const char *label;       /* the description's label ("Р2 spool (eq. 18)") */
  size_t params_off;       /* offsetof(pneu_params, its parameter group, a pneu_spool_params) */
  pneu_spool_drive drive;  /* ELECTRIC: F_em·command; PRESSURE: area·(p_face+ - p_face-) */
  pneu_plc_output command; /* ELECTRIC: the PLC command energising it */
  int face_port[2];        /* PRESSURE, faces +, -: the part's port (0 "a", 1 "b") naming the
                              chamber (or reservoir) on it, -1 none ... */
  int face_role[2];        /* ... or, the port not given, the chamber of this role (pneu_role,
                              circuit.h); -1: the atmosphere */
  int column;              /* the standard trace column it fills (PNEU_COL_XS1 ... XS4, states
                              xsN, vsN) for the first part of the netlist that has it; -1 none */
} pneu_part_spool;

/** Levels a part exists at. */
#define PNEU_PART_PROGRAM 1
#define PNEU_PART_CIRCUIT 2

/** The descriptor of a part type. */
typedef struct pneu_part_desc {
  pneu_part_role role;
  const char *label;    /* the description's label ("Р2 main distributor (eq. 18)") */
  int levels;           /* PNEU_PART_PROGRAM | PNEU_PART_CIRCUIT */
  int proportional;     /* -1: only with an on/off strategy (abcde), 1: only with a
                           proportional one (afe, profile), 0: any */
  const char *what;     /* what it is, for the messages ("proportional distributor (prop_valve)") */
  const char *needs;    /* what its strategy condition asks, for the messages */
  const pneu_part_spool *spools; /* circuit level: the spools it owns (NULL or a list ended by
                                    a NULL name); the first moves its ports ("spool") */
  const pneu_part_port *ports;
  const size_t *nports;
} pneu_part_desc;

extern const pneu_part_desc pneu_sensor_distributor_part;       /* distributor.c: Р1 */
extern const pneu_part_desc pneu_main_distributor_part;         /* distributor.c: Р2 */
extern const pneu_part_desc pneu_brake_distributor_part;        /* distributor.c: Р3 */
extern const pneu_part_desc pneu_proportional_distributor_part; /* propvalve.c: Р2, 5/3 */
extern const pneu_part_desc pneu_jet_sensor_part;               /* jetsensor.c: СА */
extern const pneu_part_desc pneu_controller_part;               /* controller.c: ПЛК */
extern const pneu_part_desc pneu_pressure_sensor_part;          /* pressuresensor.c: ДД */

/** Port name of part d, NULL if none. */
const pneu_part_port *pneu_part_find_port(const pneu_part_desc *d, const char *name);

/** The chambers the pressure sensor ДД of netlist d reads (pressuresensor.c): in[0], in[1] the
 * names of the chambers its ports a and b name; a port not given (an older file: the
 * compatibility rule) reads the jet sensor's line of its side (roles PNEU_ROLE_SENSOR1, 2).
 * Names living as long as d, "" if none. Returns the sensor's index in d's parts
 * (pneu_parts_list), -1 if d has none (the lines then too). */
int pneu_pressure_sensor_inputs(const pneu_params *p, const pneu_netlist_def *d,
                                const char *in[2]);

#endif
