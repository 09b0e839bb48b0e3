/*
 * The register map of the plant, generated from its stepper: the coils are the commands the
 * netlist has (step.h), the chamber pressures one input register each, in netlist order, after
 * the fixed entries; so the map follows the configured drive. docs/plant.md carries the map of
 * examples/paper.json (tests/cli/plant_map.sh checks it against `pneudrive plant --map`).
 */
#include <stddef.h>

#include "plant/plant_internal.h"

static void add(plant_map *m, pneu_plant_table t, pneu_plant_type ty, const char *name,
                const char *unit, double scale, const char *desc, plant_quantity q, int index) {
  if (m->n >= PLANT_MAX_ENTRIES) return;
  plant_entry *pe = &m->entry[m->n++];
  pe->e = (pneu_plant_entry){.table = t, .address = m->size[t], .type = ty, .name = name,
                             .unit = unit, .scale = scale, .desc = desc};
  pe->q = q;
  pe->index = index;
  m->size[t] += ty == PNEU_PLANT_U32 || ty == PNEU_PLANT_S32 ? 2 : 1;
}

void pneu_plant_map_build(const pneu_stepper *sp, plant_map *m) {
  *m = (plant_map){0};
  const int nc = pneu_stepper_command_count(sp);
  for (int i = 0; i < nc; ++i) {
    pneu_step_command_info ci;
    if (pneu_stepper_command_info(sp, i, &ci) == PNEU_OK && ci.kind == PNEU_STEP_SWITCH)
      add(m, PNEU_PLANT_COIL, PNEU_PLANT_BIT, ci.name, "1", 1, ci.label, Q_COMMAND, i);
  }
  add(m, PNEU_PLANT_DISCRETE_INPUT, PNEU_PLANT_BIT, "brake_engaged", "1", 1,
      "the brake acts on the carriage (alpha = 1, eq. 1)", Q_BRAKE, 0);
  add(m, PNEU_PLANT_DISCRETE_INPUT, PNEU_PLANT_BIT, "at_rest", "1", 1,
      "the carriage sticks (static friction or the brake holds it)", Q_REST, 0);
  add(m, PNEU_PLANT_DISCRETE_INPUT, PNEU_PLANT_BIT, "at_low_stop", "1", 1,
      "the carriage is on its low end stop", Q_STOP_LO, 0);
  add(m, PNEU_PLANT_DISCRETE_INPUT, PNEU_PLANT_BIT, "at_high_stop", "1", 1,
      "the carriage is on its high end stop", Q_STOP_HI, 0);
  add(m, PNEU_PLANT_DISCRETE_INPUT, PNEU_PLANT_BIT, "fault", "1", 1,
      "the solver failed: the drive is held; write 1 to reset", Q_FAULT, 0);
  add(m, PNEU_PLANT_HOLDING, PNEU_PLANT_U16, "step_count", "steps", 1,
      "lockstep: write N (1..65535) to advance N steps; answered when done, reads 0 after",
      Q_STEP_COUNT, 0);
  add(m, PNEU_PLANT_HOLDING, PNEU_PLANT_U16, "reset", "1", 1,
      "write 1: the drive back to t = 0, at rest, every command off until the commands are "
      "sampled at the next step; reads 0", Q_RESET, 0);
  int spool = 0;
  for (int i = 0; i < nc; ++i) { /* the proportional spool commands, signed */
    pneu_step_command_info ci;
    if (pneu_stepper_command_info(sp, i, &ci) == PNEU_OK && ci.kind == PNEU_STEP_PROPORTIONAL) {
      add(m, PNEU_PLANT_HOLDING, PNEU_PLANT_S16, ci.name, "1/10000", 1e4,
          "proportional spool position command, -10000 to 10000 of full opening (+: supply to "
          "chamber 1, chamber 2 to exhaust); the stepper motor ramps to it at its rate limit",
          Q_COMMAND, i);
      spool = 1;
    }
  }
  add(m, PNEU_PLANT_INPUT_REGISTER, PNEU_PLANT_U32, "time", "us", 1e6,
      "simulated time since start or reset (wraps after 71 min)", Q_TIME, 0);
  add(m, PNEU_PLANT_INPUT_REGISTER, PNEU_PLANT_S32, "x", "um", 1e6, "carriage position",
      Q_X, 0);
  add(m, PNEU_PLANT_INPUT_REGISTER, PNEU_PLANT_S32, "v", "um/s", 1e6, "carriage speed", Q_V,
      0);
  add(m, PNEU_PLANT_INPUT_REGISTER, PNEU_PLANT_S32, "dd_slow", "Pa", 1,
      "pressure sensor ДД: P3 - P4 (jet sensor lines)", Q_DD_SLOW, 0);
  add(m, PNEU_PLANT_INPUT_REGISTER, PNEU_PLANT_S32, "dd_brake", "Pa", 1,
      "pressure sensor ДД: P4 - p_a", Q_DD_BRAKE, 0);
  add(m, PNEU_PLANT_INPUT_REGISTER, PNEU_PLANT_U32, "steps", "steps", 1,
      "steps taken since start or reset", Q_STEPS, 0);
  add(m, PNEU_PLANT_INPUT_REGISTER, PNEU_PLANT_U32, "overruns", "steps", 1,
      "real time: steps that finished after the next step's deadline", Q_OVERRUNS, 0);
  add(m, PNEU_PLANT_INPUT_REGISTER, PNEU_PLANT_U32, "events", "1", 1,
      "events located (switches of the drive, command changes)", Q_EVENTS, 0);
  add(m, PNEU_PLANT_INPUT_REGISTER, PNEU_PLANT_U16, "status", "1", 1,
      "0 running, 1 solver failed (drive held; reset to go on)", Q_STATUS, 0);
  if (spool)
    add(m, PNEU_PLANT_INPUT_REGISTER, PNEU_PLANT_S16, "spool", "1/10000", 1e4,
        "proportional spool position u, of full opening", Q_SPOOL, 0);
  const int np = pneu_stepper_pressure_count(sp);
  for (int i = 0; i < np; ++i)
    add(m, PNEU_PLANT_INPUT_REGISTER, PNEU_PLANT_U16, pneu_stepper_pressure_name(sp, i), "mbar",
        1e-2, "chamber pressure, absolute", Q_PRESSURE, i);
}
