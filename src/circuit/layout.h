/*
 * The circuit's state vector and indicators: their limits, the roles of the chambers the
 * engine's parts read, and the indices of the states in y (pneu_layout).
 *
 * Continuous states (program level; circuit level adds the spools; the spring-applied brake
 * adds its piston):
 *   x, v            carriage, eq. (1)
 *   p<chamber>      the netlist's chambers, in its order, eqs. (10)-(16), (19); the parts read
 *                   theirs by role (chamber 1 and 2, the jet sensor's lines, the brake channel,
 *                   the pilot channel: role_ip) or by the chambers their ports name
 *   xs1..4, vs1..4  the spools of the netlist's parts (circuit level), eqs. (17)-(20), spools.c
 *   xt, vt          brake piston (spring-applied brake), eq. (3)
 *   x_NAME, v_NAME  each body of the netlist after the first, eq. (1) (pneu_xbody)
 */
#ifndef PNEU_CIRCUIT_LAYOUT_H
#define PNEU_CIRCUIT_LAYOUT_H

#include "mech/body.h"

/* x, v (2) + PNEU_NET_MAX_CHAMBERS pressures and temperatures (32) + four spools (8) + brake
 * piston (2); the indicators: carriage (4), PLC (3), brake (2), spools (8), one per switched
 * edge (at most PNEU_NET_MAX_EDGES) */
#define PNEU_MAX_STATES 192 /* with the lines' cells and faces (line.c; the netlist check bounds it) */
#define PNEU_MAX_ROOTS 64
#define PNEU_MAX_EVENTS_PER_STEP 16

/** Event indicators of the carriage's end stops (low, high) and of α (pressure-applied brake). */
#define PNEU_CONTACT_NROOTS 2
#define PNEU_ALPHA_NROOTS 1

/** Most spool bodies a circuit has: the spools its parts declare (parts.h; the article's drive
 * at the circuit level has four); the netlist check bounds them. */
#define PNEU_MAX_SPOOLS 8
/** The spools with a standard trace column (PNEU_COL_XS1 ... PNEU_COL_XS4). */
#define PNEU_STD_SPOOLS 4

/** Most bodies (netlist type "body") of a circuit: the first is the carriage of eq. (1), its
 * states x, v; each further one has its own states x_NAME, v_NAME and indicators. */
#define PNEU_MAX_BODIES 4
/** Most brakes (netlist type "brake") of a circuit: the first is the article's ПЦ2/ПЦ3 (its
 * channel the chamber of volume brake.channel, its piston's states xt, vt, the columns F_brake_N
 * and xt_m); each further one has its own states, columns and indicators. */
#define PNEU_MAX_BRAKES 4

/** Event indicators of a further body: stick/slip (2) and its end stops (2). */
#define PNEU_XBODY_NROOTS (PNEU_BODY_NROOTS + PNEU_CONTACT_NROOTS)

/** The chambers the engine's parts read (netbuild.c), each taken by the chamber of its volume
 * law whatever its name (in the article's drive P1, P2, P5, P3, P4, Py). */
typedef enum pneu_role {
  PNEU_ROLE_SIDE1 = 0, /* cylinder.side1: the carriage's +x side (column p1_Pa, G1) */
  PNEU_ROLE_SIDE2,     /* cylinder.side2: its -x side (p2_Pa, G2) */
  PNEU_ROLE_BRAKE,     /* brake.channel: the brake's control channel (p5_Pa) */
  PNEU_ROLE_SENSOR1,   /* sensor.line1: the jet sensor's line 1 (p3_Pa) */
  PNEU_ROLE_SENSOR2,   /* sensor.line2: its line 2 (p4_Pa) */
  PNEU_ROLE_PILOT,     /* sensor.pilot_volume, circuit level: Р3's pilot channel (py_Pa) */
  PNEU_ROLE_COUNT
} pneu_role;

/** Indices of the states in y; -1 where the state does not exist at this level. */
typedef struct pneu_layout {
  int n;
  int x, v, xt, vt; /* the chambers' pressures: pneu_circuit.role_ip, the nodes' ch.ip */
  int u; /* spool position of the proportional Р2 (strategies afe, profile), else -1 */
  int xs[PNEU_MAX_SPOOLS], vs[PNEU_MAX_SPOOLS]; /* spool positions and speeds (else -1) */
  int bx[PNEU_MAX_BODIES], bv[PNEU_MAX_BODIES]; /* the bodies' positions and speeds, netlist
                                                   order (bx[0] = x, bv[0] = v; else -1) */
  int tx[PNEU_MAX_BRAKES], tv[PNEU_MAX_BRAKES]; /* the spring-applied brakes' pistons, netlist
                                                   order (tx[0] = xt, tv[0] = vt; else -1) */
} pneu_layout;

#endif
