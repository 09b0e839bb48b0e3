/*
 * The register map of the plant, generated from its stepper: the coils are the commands the
 * netlist has (step.h), the chamber pressures one input register each, in netlist order, after
 * the fixed entries; so the map follows the configured drive. docs/plant.md carries the map of
 * examples/paper.json (tests/cli/plant_map.sh checks it against `pneudrive plant --map`).
 */
#include <stddef.h>
#include <stdio.h>

#include "plant/plant_internal.h"

/* How often a row of the map stands in it. */
typedef enum map_repeat {
  ONCE,          /* one entry */
  EACH_SWITCH,   /* one per switching command of the netlist, named and described by it */
  EACH_SPOOL,    /* one per proportional spool command, named by it */
  IF_SPOOL,      /* one entry if the netlist has a proportional spool */
  EACH_PRESSURE, /* one per chamber, named by it */
  EACH_FLOW      /* one per component whose type gives its flow a column, named by it */
} map_repeat;

typedef struct map_row {
  map_repeat rep;
  pneu_plant_table table;
  pneu_plant_type type;
  const char *name; /* NULL: the command's or the chamber's */
  const char *unit;
  double scale;
  const char *desc; /* NULL: the command's label */
  plant_quantity q;
} map_row;

/* The map in its order; addresses follow from it, table by table. */
static const map_row rows[] = {
    {EACH_SWITCH, PNEU_PLANT_COIL, PNEU_PLANT_BIT, NULL, "1", 1, NULL, Q_COMMAND},
    {ONCE, PNEU_PLANT_DISCRETE_INPUT, PNEU_PLANT_BIT, "brake_engaged", "1", 1,
     "the brake acts on the carriage (alpha = 1, eq. 1)", Q_BRAKE},
    {ONCE, PNEU_PLANT_DISCRETE_INPUT, PNEU_PLANT_BIT, "at_rest", "1", 1,
     "the carriage sticks (static friction or the brake holds it)", Q_REST},
    {ONCE, PNEU_PLANT_DISCRETE_INPUT, PNEU_PLANT_BIT, "at_low_stop", "1", 1,
     "the carriage is on its low end stop", Q_STOP_LO},
    {ONCE, PNEU_PLANT_DISCRETE_INPUT, PNEU_PLANT_BIT, "at_high_stop", "1", 1,
     "the carriage is on its high end stop", Q_STOP_HI},
    {ONCE, PNEU_PLANT_DISCRETE_INPUT, PNEU_PLANT_BIT, "fault", "1", 1,
     "the solver failed: the drive is held; write 1 to reset", Q_FAULT},
    {ONCE, PNEU_PLANT_HOLDING, PNEU_PLANT_U16, "step_count", "steps", 1,
     "lockstep: write N (1..65535) to advance N steps; answered when done, reads 0 after",
     Q_STEP_COUNT},
    {ONCE, PNEU_PLANT_HOLDING, PNEU_PLANT_U16, "reset", "1", 1,
     "write 1: the drive back to t = 0, at rest, every command off until the commands are "
     "sampled at the next step; reads 0",
     Q_RESET},
    {EACH_SPOOL, PNEU_PLANT_HOLDING, PNEU_PLANT_S16, NULL, "1/10000", 1e4,
     "proportional spool position command, -10000 to 10000 of full opening (+: supply to "
     "chamber 1, chamber 2 to exhaust); the stepper motor ramps to it at its rate limit",
     Q_COMMAND},
    {ONCE, PNEU_PLANT_INPUT_REGISTER, PNEU_PLANT_U32, "time", "us", 1e6,
     "simulated time since start or reset (wraps after 71 min)", Q_TIME},
    {ONCE, PNEU_PLANT_INPUT_REGISTER, PNEU_PLANT_S32, "x", "um", 1e6, "carriage position", Q_X},
    {ONCE, PNEU_PLANT_INPUT_REGISTER, PNEU_PLANT_S32, "v", "um/s", 1e6, "carriage speed", Q_V},
    {ONCE, PNEU_PLANT_INPUT_REGISTER, PNEU_PLANT_S32, "dd_slow", "Pa", 1,
     "pressure sensor ДД: P3 - P4 (jet sensor lines)", Q_DD_SLOW},
    {ONCE, PNEU_PLANT_INPUT_REGISTER, PNEU_PLANT_S32, "dd_brake", "Pa", 1,
     "pressure sensor ДД: P4 - p_a", Q_DD_BRAKE},
    {ONCE, PNEU_PLANT_INPUT_REGISTER, PNEU_PLANT_U32, "steps", "steps", 1,
     "steps taken since start or reset", Q_STEPS},
    {ONCE, PNEU_PLANT_INPUT_REGISTER, PNEU_PLANT_U32, "overruns", "steps", 1,
     "real time: steps that finished after the next step's deadline", Q_OVERRUNS},
    {ONCE, PNEU_PLANT_INPUT_REGISTER, PNEU_PLANT_U32, "events", "1", 1,
     "events located (switches of the drive, command changes)", Q_EVENTS},
    {ONCE, PNEU_PLANT_INPUT_REGISTER, PNEU_PLANT_U16, "status", "1", 1,
     "0 running, 1 solver failed (drive held; reset to go on)", Q_STATUS},
    {IF_SPOOL, PNEU_PLANT_INPUT_REGISTER, PNEU_PLANT_S16, "spool", "1/10000", 1e4,
     "proportional spool position u, of full opening", Q_SPOOL},
    {EACH_PRESSURE, PNEU_PLANT_INPUT_REGISTER, PNEU_PLANT_U16, NULL, "mbar", 1e-2,
     "chamber pressure, absolute", Q_PRESSURE},
    {EACH_FLOW, PNEU_PLANT_INPUT_REGISTER, PNEU_PLANT_S32, NULL, "mg/s", 1e6,
     "mass flow of the component, from its port a to b (its type's flow column)", Q_FLOW},
};

/* Append the entry of row r (name and description where it has none) for index. */
static void add(plant_map *m, const map_row *r, const char *name, const char *desc, int index) {
  if (m->n >= PLANT_MAX_ENTRIES) return;
  const pneu_plant_table t = r->table;
  plant_entry *pe = &m->entry[m->n++];
  pe->e = (pneu_plant_entry){.table = t, .address = m->size[t], .type = r->type,
                             .name = r->name ? r->name : name, .unit = r->unit,
                             .scale = r->scale, .desc = r->desc ? r->desc : desc};
  pe->q = r->q;
  pe->index = index;
  m->size[t] += r->type == PNEU_PLANT_U32 || r->type == PNEU_PLANT_S32 ? 2 : 1;
}

/* The entry just added for row r: its description names the body the controller reads when
 * that is not the netlist's first (the carriage of the rows' words). */
static void body_desc(plant_map *m, const map_row *r, const pneu_stepper *sp) {
  static const struct { plant_quantity q; const char *what; } said[] = {
      {Q_X, "position"}, {Q_V, "speed"}, {Q_REST, "at rest (stuck)"},
      {Q_STOP_LO, "on its low end stop"}, {Q_STOP_HI, "on its high end stop"}};
  const char *body = pneu_stepper_body(sp);
  if (!body || m->n == 0) return;
  for (size_t k = 0; k < sizeof said / sizeof said[0]; ++k)
    if (r->q == said[k].q) {
      char *d = m->body_desc[k];
      snprintf(d, sizeof m->body_desc[0], "body %.24s %s (the controller's)", body, said[k].what);
      m->entry[m->n - 1].e.desc = d;
    }
}

/* Append row r once per command of kind `kind`; 1 if there was one. */
static int add_commands(plant_map *m, const map_row *r, const pneu_stepper *sp,
                        pneu_step_command_kind kind) {
  int any = 0;
  for (int i = 0; i < pneu_stepper_command_count(sp); ++i) {
    pneu_step_command_info ci;
    if (pneu_stepper_command_info(sp, i, &ci) == PNEU_OK && ci.kind == kind) {
      add(m, r, ci.name, ci.label, i);
      any = 1;
    }
  }
  return any;
}

void pneu_plant_map_build(const pneu_stepper *sp, plant_map *m) {
  *m = (plant_map){0};
  int spool = 0;
  for (size_t k = 0; k < sizeof rows / sizeof rows[0]; ++k) {
    const map_row *r = &rows[k];
    switch (r->rep) {
      case ONCE: add(m, r, NULL, NULL, 0); body_desc(m, r, sp); break;
      case EACH_SWITCH: add_commands(m, r, sp, PNEU_STEP_SWITCH); break;
      case EACH_SPOOL: spool = add_commands(m, r, sp, PNEU_STEP_PROPORTIONAL); break;
      case IF_SPOOL:
        if (spool) add(m, r, NULL, NULL, 0);
        break;
      case EACH_PRESSURE:
        for (int i = 0; i < pneu_stepper_pressure_count(sp); ++i)
          add(m, r, pneu_stepper_pressure_name(sp, i), NULL, i);
        break;
      case EACH_FLOW:
        for (int i = 0; i < pneu_stepper_flow_count(sp); ++i)
          add(m, r, pneu_stepper_flow_name(sp, i), NULL, i);
        break;
    }
  }
}
