/* Hybrid 1-DOF body: stick/slip friction and rigid stops, see body.h. Eqs. (1), (3), (17)-(20). */
#include "mech/body.h"

#include <math.h>

double pneu_body_accel(const pneu_body *b, int mode, double v, double F, double F_x) {
  const double fr = b->F_coulomb + F_x;
  switch (mode) {
    case PNEU_BODY_SLIP_POS:
      return (F - b->k_visc * v - fr) / b->mass;
    case PNEU_BODY_SLIP_NEG:
      return (F - b->k_visc * v + fr) / b->mass;
    default:
      return 0.0;
  }
}

double pneu_body_friction(const pneu_body *b, int mode, double F, double F_x) {
  switch (mode) {
    case PNEU_BODY_SLIP_POS:
      return -(b->F_coulomb + F_x);
    case PNEU_BODY_SLIP_NEG:
      return b->F_coulomb + F_x;
    default:
      return -F;
  }
}

void pneu_body_roots(const pneu_body *b, int mode, double x, double v, double F, double F_x,
                     double g[2]) {
  const double lim = b->F_static + F_x;
  switch (mode) {
    case PNEU_BODY_SLIP_POS:
      g[0] = v;
      g[1] = b->rigid ? b->x_hi - x : 1.0;
      break;
    case PNEU_BODY_SLIP_NEG:
      g[0] = v;
      g[1] = b->rigid ? x - b->x_lo : 1.0;
      break;
    case PNEU_BODY_STICK:
      g[0] = F - lim;
      g[1] = F + lim;
      break;
    case PNEU_BODY_AT_LO:
      g[0] = F - lim;
      g[1] = 1.0;
      break;
    default: /* AT_HI */
      g[0] = F + lim;
      g[1] = 1.0;
      break;
  }
}

/* Mode of a body whose speed has just become zero at x under force F. */
static int zero_speed_mode(const pneu_body *b, double x, double F, double F_x) {
  const double lim = b->F_static + F_x;
  if (F > lim) {
    if (b->rigid && x >= b->x_hi) return PNEU_BODY_AT_HI;
    return PNEU_BODY_SLIP_POS;
  }
  if (F < -lim) {
    if (b->rigid && x <= b->x_lo) return PNEU_BODY_AT_LO;
    return PNEU_BODY_SLIP_NEG;
  }
  if (b->rigid && x <= b->x_lo) return PNEU_BODY_AT_LO;
  if (b->rigid && x >= b->x_hi) return PNEU_BODY_AT_HI;
  return PNEU_BODY_STICK;
}

double pneu_body_hold_margin(const pneu_body *b, double F, double F_x) {
  return b->F_static + F_x - fabs(F);
}

int pneu_body_rest_mode(const pneu_body *b, double x, double F, double F_x) {
  return zero_speed_mode(b, x, F, F_x);
}

int pneu_body_transition(const pneu_body *b, int mode, int which, double *x, double *v, double F,
                         double F_x) {
  switch (mode) {
    case PNEU_BODY_SLIP_POS:
    case PNEU_BODY_SLIP_NEG:
      if (which == 1) { /* reached a rigid stop: inelastic impact */
        *x = mode == PNEU_BODY_SLIP_POS ? b->x_hi : b->x_lo;
        *v = 0.0;
        return mode == PNEU_BODY_SLIP_POS ? PNEU_BODY_AT_HI : PNEU_BODY_AT_LO;
      }
      *v = 0.0; /* speed reversal: stick, or slip on in the direction of the force */
      return zero_speed_mode(b, *x, F, F_x);
    case PNEU_BODY_STICK:
      return which == 0 ? PNEU_BODY_SLIP_POS : PNEU_BODY_SLIP_NEG;
    case PNEU_BODY_AT_LO:
      return PNEU_BODY_SLIP_POS;
    default:
      return PNEU_BODY_SLIP_NEG;
  }
}

const char *pneu_body_mode_name(int mode) {
  static const char *const names[] = {[PNEU_BODY_STICK] = "stuck",
                                      [PNEU_BODY_SLIP_POS] = "sliding +x",
                                      [PNEU_BODY_SLIP_NEG] = "sliding -x",
                                      [PNEU_BODY_AT_LO] = "at its low stop",
                                      [PNEU_BODY_AT_HI] = "at its high stop"};
  return mode >= 0 && mode < (int)(sizeof names / sizeof names[0]) ? names[mode] : "?";
}
