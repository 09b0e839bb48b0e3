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
 * Compatibility: a netlist that declares no part of a type gets that type's part under the
 * article's name (R1, R2, R3, SA, PLC: `article`), so every old file reads as before;
 * `pneudrive convert` writes them out.
 */
#ifndef PNEU_CIRCUIT_PARTS_H
#define PNEU_CIRCUIT_PARTS_H

#include <stddef.h>

#include "pneudrive/params.h"

/** What one factor of a port's opening follows. */
typedef enum pneu_port_factor_kind {
  PNEU_PF_NONE = 0,  /* no factor (the list ends; the first one: the port is shut) */
  PNEU_PF_ONE,       /* constant 1 */
  PNEU_PF_PLC,       /* the PLC command arg (pneu_plc_output), 0/1 */
  PNEU_PF_SPOOL,     /* the position of the circuit's spool arg (0..3) over its stroke */
  PNEU_PF_TABLE,     /* the jet sensor's area table arg (1, 2) over the restriction's area */
  PNEU_PF_PROP       /* the proportional spool u: a(u), invert: a(-u) (propvalve.c) */
} pneu_port_factor_kind;

/** Who sets a factor, for the description and the stepper's command names. */
typedef enum pneu_port_via {
  PNEU_VIA_SELF = 0, /* the part itself */
  PNEU_VIA_PLC,      /* the netlist's controller (the part of role PNEU_PART_CONTROLLER) */
  PNEU_VIA_SPOOL     /* the spool body of the factor ("spool1" ... "spool4") */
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
  PNEU_PART_CONTROLLER       /* the PLC: its commands, its pilot solenoid */
} pneu_part_role;

/** Levels a part exists at. */
#define PNEU_PART_PROGRAM 1
#define PNEU_PART_CIRCUIT 2

/** The descriptor of a part type. */
typedef struct pneu_part_desc {
  pneu_part_role role;
  const char *article;  /* the article's name of the part, added implicitly to a netlist that
                           declares none of this type ("R2") */
  const char *label;    /* the description's label ("Р2 main distributor (eq. 18)") */
  int levels;           /* PNEU_PART_PROGRAM | PNEU_PART_CIRCUIT */
  int proportional;     /* -1: only with an on/off strategy (abcde), 1: only with a
                           proportional one (afe, profile), 0: any */
  const char *what;     /* what it is, for the messages ("proportional R2") */
  const char *needs;    /* what its strategy condition asks, for the messages */
  int spool;            /* circuit level: the index of the spool that moves it (-1: none) */
  const pneu_part_port *ports;
  const size_t *nports;
} pneu_part_desc;

extern const pneu_part_desc pneu_sensor_distributor_part;       /* distributor.c: Р1 */
extern const pneu_part_desc pneu_main_distributor_part;         /* distributor.c: Р2 */
extern const pneu_part_desc pneu_brake_distributor_part;        /* distributor.c: Р3 */
extern const pneu_part_desc pneu_proportional_distributor_part; /* propvalve.c: Р2, 5/3 */
extern const pneu_part_desc pneu_jet_sensor_part;               /* jetsensor.c: СА */
extern const pneu_part_desc pneu_controller_part;               /* controller.c: ПЛК */

/** Port name of part d, NULL if none. */
const pneu_part_port *pneu_part_find_port(const pneu_part_desc *d, const char *name);

#endif
