/*
 * The plant's private parts (src/plant/): the register map built from the stepper (map.c) and
 * what each entry shows or sets, used by the server (server.c).
 */
#ifndef PNEU_PLANT_INTERNAL_H
#define PNEU_PLANT_INTERNAL_H

#include "pneudrive/plant.h"

/** What a map entry stands for. */
typedef enum plant_quantity {
  Q_COMMAND,    /* coil (switch) or holding register (spool position): command `index` */
  Q_STEP_COUNT, /* holding: lockstep, steps to advance */
  Q_RESET,      /* holding: 1 resets the drive */
  Q_BRAKE,      /* discrete: brake engaged */
  Q_REST,       /* discrete: carriage at rest */
  Q_STOP_LO,    /* discrete: on the low end stop */
  Q_STOP_HI,    /* discrete: on the high end stop */
  Q_FAULT,      /* discrete: the solver failed */
  Q_TIME,       /* input: simulated time */
  Q_X,          /* input: position */
  Q_V,          /* input: speed */
  Q_DD_SLOW,    /* input: ДД P3 - P4 */
  Q_DD_BRAKE,   /* input: ДД P4 - p_a */
  Q_STEPS,      /* input: steps since start or reset */
  Q_OVERRUNS,   /* input: real-time overruns */
  Q_EVENTS,     /* input: events located */
  Q_STATUS,     /* input: status / fault code */
  Q_SPOOL,      /* input: proportional spool position */
  Q_PRESSURE,   /* input: chamber `index` */
  Q_FLOW        /* input: component flow `index` (a type with a flow column) */
} plant_quantity;

#define PLANT_MAX_ENTRIES (PNEU_STEP_MAX_COMMANDS + PNEU_STEP_MAX_PRESSURES + 64)

typedef struct plant_entry {
  pneu_plant_entry e;
  plant_quantity q;
  int index;
} plant_entry;

typedef struct plant_map {
  int n;
  plant_entry entry[PLANT_MAX_ENTRIES];
  int size[4]; /* bits or registers of each table (pneu_plant_table) */
  char body_desc[5][80]; /* the descriptions of x, v, at rest and the stops naming the body the
                            controller reads when it is not the first (pneu_stepper_body) */
} plant_map;

/** Build the map of a stepper. */
void pneu_plant_map_build(const pneu_stepper *sp, plant_map *m);

/** Status register values. */
enum { PLANT_STATUS_OK = 0, PLANT_STATUS_SOLVER_FAILED = 1 };

#endif
