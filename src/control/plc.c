/* The PLC's switching logic, see plc.h. */
#include "control/plc.h"

#include "pneudrive/trace.h"

void pneu_plc_start(pneu_plc *plc, int level) {
  *plc = (pneu_plc){0};
  plc->level = level;
  plc->phase = PNEU_PHASE_ACCEL;
  plc->supply = 1;
  plc->drain_fast = 1;
  plc->drain = 1;
  plc->feed2 = 0;
  plc->sensor = 1;
}

void pneu_plc_roots(const pneu_plc *plc, const pneu_control_params *cp, const pneu_plc_inputs *in,
                    double g[PNEU_PLC_NROOTS]) {
  if (plc->strategy != PNEU_STRATEGY_ABCDE) { /* afe, profile: Р2 commanded by propvalve.c */
    g[0] = g[1] = g[2] = 1.0;
    return;
  }
  if (plc->level == PNEU_LEVEL_PROGRAM) {
    g[PNEU_PLC_IND_SLOW] = plc->cmd_b ? 1.0 : in->x - cp->x_slow;
    g[PNEU_PLC_IND_BRAKE] = plc->cmd_d ? 1.0 : in->x - cp->x_brake;
    g[PNEU_PLC_IND_CLOSE] = plc->cmd_c ? 1.0 : in->x - cp->x_close;
  } else {
    g[PNEU_PLC_IND_SLOW] = plc->cmd_b ? 1.0 : in->dd_slow - cp->dp_slow;
    g[PNEU_PLC_IND_BRAKE] = plc->cmd_d ? 1.0 : in->dd_brake - cp->dp_brake;
    g[PNEU_PLC_IND_CLOSE] = 1.0;
  }
}

int pneu_plc_armed(const pneu_plc *plc, pneu_plc_indicator which) {
  if (plc->strategy != PNEU_STRATEGY_ABCDE) return 0;
  switch (which) {
    case PNEU_PLC_IND_SLOW: return !plc->cmd_b;
    case PNEU_PLC_IND_BRAKE: return !plc->cmd_d;
    case PNEU_PLC_IND_CLOSE:
      return plc->level == PNEU_LEVEL_PROGRAM && !plc->cmd_c; /* circuit: C comes with D */
    default: return 0;
  }
}

unsigned pneu_plc_fire(pneu_plc *plc, pneu_plc_indicator which, int direction) {
  if (direction < 0) return 0; /* crossed back below a threshold: no command */
  unsigned issued = 0;
  if (which == PNEU_PLC_IND_SLOW && !plc->cmd_b) {
    plc->cmd_b = 1;
    plc->drain_fast = 0;
    plc->feed2 = 1;
    plc->phase = PNEU_PHASE_SLOW;
    issued |= 1u << PNEU_PHASE_SLOW;
  } else if (which == PNEU_PLC_IND_BRAKE && !plc->cmd_d) {
    plc->cmd_d = 1;
    plc->brake = 1;
    plc->phase = PNEU_PHASE_BRAKE;
    issued |= 1u << PNEU_PHASE_BRAKE;
    if (plc->level == PNEU_LEVEL_CIRCUIT && !plc->cmd_c) { /* Р2 de-energised with D */
      plc->cmd_c = 1;
      plc->supply = 0;
      issued |= 1u << PNEU_PHASE_CLOSED;
    }
  } else if (which == PNEU_PLC_IND_CLOSE && !plc->cmd_c) {
    plc->cmd_c = 1;
    plc->supply = 0;
    plc->drain = 0;
    plc->drain_fast = 0;
    if (!plc->cmd_d) plc->phase = PNEU_PHASE_CLOSED;
    issued |= 1u << PNEU_PHASE_CLOSED;
  }
  return issued;
}
