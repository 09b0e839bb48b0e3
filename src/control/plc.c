/* The PLC's switching logic, see plc.h. */
#include "control/plc.h"

#include <math.h>
#include <stdint.h>

#include "pneudrive/gas.h"
#include "pneudrive/trace.h"

/* ---- feedback: measurement ------------------------------------------------------------ */

static uint64_t splitmix64(uint64_t *s) {
  uint64_t z = (*s += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

enum { NOISE_TERMS = 8 };

/* Unit-RMS noise ν(t) of stream `which` (0 position, 1 speed). */
static double noise(const pneu_feedback_params *fb, int which, double t) {
  uint64_t s = (uint64_t)fb->seed * 2u + (uint64_t)which;
  double sum = 0.0;
  for (int k = 0; k < NOISE_TERMS; ++k) {
    const double r1 = (double)(splitmix64(&s) >> 11) * 0x1.0p-53;
    const double r2 = (double)(splitmix64(&s) >> 11) * 0x1.0p-53;
    const double f = fb->noise_bw * pow(10.0, -r1); /* log-uniform in [bw/10, bw] */
    sum += sin(2.0 * PNEU_PI * f * t + 2.0 * PNEU_PI * r2);
  }
  return sum * sqrt(2.0 / NOISE_TERMS);
}

void pneu_plc_measure(const pneu_feedback_params *fb, double t, double x, double v, double *xm,
                      double *vm) {
  *xm = fb->noise_x > 0 ? x + fb->noise_x * noise(fb, 0, t) : x;
  *vm = fb->noise_v > 0 ? v + fb->noise_v * noise(fb, 1, t) : v;
}

/* Feedback's indicators (program level): B when the distance left to the target, measured,
 * falls below the braking distance planned from the measured speed, D when it falls below
 * the distance the brake's lag takes at that speed; each waits the delay once met (its
 * indicator then the timer t - due). Rising through zero fires; D is armed after B; C stays the
 * position threshold x_close. */
static void feedback_roots(const pneu_plc *plc, const pneu_control_params *cp,
                           const pneu_plc_inputs *in, double g[PNEU_PLC_NROOTS]) {
  const pneu_feedback_params *fb = &cp->fb;
  double xm, vm;
  pneu_plc_measure(fb, in->t, in->x, in->v, &xm, &vm);
  const double left = cp->x_target - xm;
  if (plc->cmd_b)
    g[PNEU_PLC_IND_SLOW] = 1.0;
  else if (plc->sensed_b)
    g[PNEU_PLC_IND_SLOW] = in->t - plc->due_b;
  else
    g[PNEU_PLC_IND_SLOW] = vm * fabs(vm) / (2.0 * fb->decel) + fb->creep - left;
  if (plc->cmd_d)
    g[PNEU_PLC_IND_BRAKE] = 1.0;
  else if (!plc->cmd_b)
    g[PNEU_PLC_IND_BRAKE] = -1.0; /* waits for B */
  else if (plc->sensed_d)
    g[PNEU_PLC_IND_BRAKE] = in->t - plc->due_d;
  else
    g[PNEU_PLC_IND_BRAKE] = vm * fb->brake_time - left;
  g[PNEU_PLC_IND_CLOSE] = plc->cmd_c ? 1.0 : in->x - cp->x_close;
}

int pneu_plc_final(const pneu_plc *plc) {
  return plc->brake && (pneu_strategy_proportional(plc->strategy) || plc->cmd_c);
}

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
  if (plc->strategy == PNEU_STRATEGY_FEEDBACK && plc->level == PNEU_LEVEL_PROGRAM) {
    feedback_roots(plc, cp, in, g);
    return;
  }
  if (plc->strategy != PNEU_STRATEGY_ABCDE || plc->external) { /* afe, profile: Р2 commanded
                                                                  by propvalve.c; or signals */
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
  if (pneu_strategy_proportional(plc->strategy) || plc->external) return 0;
  switch (which) {
    case PNEU_PLC_IND_SLOW: return !plc->cmd_b;
    case PNEU_PLC_IND_BRAKE:
      return !plc->cmd_d && (plc->strategy != PNEU_STRATEGY_FEEDBACK || plc->cmd_b);
    case PNEU_PLC_IND_CLOSE:
      return plc->level == PNEU_LEVEL_PROGRAM && !plc->cmd_c; /* circuit: C comes with D */
    default: return 0;
  }
}

unsigned pneu_plc_fire(pneu_plc *plc, pneu_plc_indicator which, int direction) {
  if (direction < 0) return 0; /* crossed back below a threshold: no command */
  if (plc->strategy == PNEU_STRATEGY_FEEDBACK && plc->delay > 0) { /* met: wait the delay */
    if (which == PNEU_PLC_IND_SLOW && !plc->cmd_b && !plc->sensed_b) {
      plc->sensed_b = 1;
      plc->due_b = plc->t_now + plc->delay;
      return 1u << PNEU_PLC_SENSED_SLOW;
    }
    if (which == PNEU_PLC_IND_BRAKE && plc->cmd_b && !plc->cmd_d && !plc->sensed_d) {
      plc->sensed_d = 1;
      plc->due_d = plc->t_now + plc->delay;
      return 1u << PNEU_PLC_SENSED_BRAKE;
    }
  }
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
    if (plc->strategy == PNEU_STRATEGY_FEEDBACK && !plc->cmd_c) {
      /* feedback: the PLC that computes D shuts supply and drain with it (the cycle's final
       * valves; a close point beyond the rest would leave the supply open) */
      plc->cmd_c = 1;
      plc->supply = plc->drain = plc->drain_fast = 0;
      issued |= 1u << PNEU_PHASE_CLOSED;
    }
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

/* ---- the valve commands as fields; commands from outside ------------------------------ */

size_t pneu_plc_output_offset(pneu_plc_output out) {
  switch (out) {
    case PNEU_PLC_OUT_SUPPLY: return offsetof(pneu_plc, supply);
    case PNEU_PLC_OUT_DRAIN_FAST: return offsetof(pneu_plc, drain_fast);
    case PNEU_PLC_OUT_DRAIN: return offsetof(pneu_plc, drain);
    case PNEU_PLC_OUT_FEED2: return offsetof(pneu_plc, feed2);
    case PNEU_PLC_OUT_SENSOR: return offsetof(pneu_plc, sensor);
    case PNEU_PLC_OUT_BRAKE:
    default: return offsetof(pneu_plc, brake);
  }
}

int *pneu_plc_output_field(pneu_plc *plc, pneu_plc_output out) {
  return (int *)(void *)((char *)plc + pneu_plc_output_offset(out));
}

void pneu_plc_hold_external(pneu_plc *plc) { plc->cmd_b = plc->cmd_c = plc->cmd_d = 1; }

unsigned pneu_plc_follow(pneu_plc *plc, const int cmds[PNEU_PLC_OUT_COUNT], int *changed) {
  const int first = !plc->external;
  plc->external = 1;
  for (int k = 0; k < PNEU_PLC_OUT_COUNT; ++k) {
    int *f = pneu_plc_output_field(plc, (pneu_plc_output)k);
    if (cmds[k] >= 0 && *f != cmds[k]) {
      *f = cmds[k];
      *changed = 1;
    }
  }
  unsigned issued = 0;
  if (first) plc->cmd_b = plc->cmd_c = plc->cmd_d = 0; /* none issued yet */
  if (!plc->cmd_b && plc->level == PNEU_LEVEL_PROGRAM && !plc->drain_fast && plc->supply) {
    plc->cmd_b = 1;
    issued |= 1u << PNEU_PHASE_SLOW;
  }
  if (!plc->cmd_d && plc->brake) {
    plc->cmd_d = 1;
    issued |= 1u << PNEU_PHASE_BRAKE;
  }
  if (!plc->cmd_c && !plc->supply && !plc->drain && !plc->drain_fast) {
    plc->cmd_c = 1;
    issued |= 1u << PNEU_PHASE_CLOSED;
  }
  if (plc->phase != PNEU_PHASE_STOPPED) plc->phase = pneu_plc_external_phase(plc);
  return issued;
}

int pneu_plc_external_phase(const pneu_plc *plc) {
  return plc->brake                                               ? PNEU_PHASE_BRAKE
         : !plc->supply                                           ? PNEU_PHASE_CLOSED
         : plc->level == PNEU_LEVEL_PROGRAM && !plc->drain_fast   ? PNEU_PHASE_SLOW
                                                                  : PNEU_PHASE_ACCEL;
}
