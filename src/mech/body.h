/*
 * A rigid body on one axis with viscous and Coulomb friction, a real stick state and optional
 * rigid (inelastic) stops: the hybrid element shared by the carriage (eq. 1), the brake piston
 * (eq. 3) and the four spools (eqs. 17-20).
 *
 * Continuous dynamics, per mode:
 *   SLIP_POS / SLIP_NEG:  m·a = F - k·v ∓ (F_c + F_x)     (F_x: extra friction, e.g. the brake α·F_т)
 *   STICK, AT_LO, AT_HI:  a = 0, v = 0
 * F is every other force on the body (pressure, springs, external, compliant stops).
 * Mode changes are located by the solver through two event indicators per body (pneu_body_roots)
 * and applied by pneu_body_transition; nothing switches inside the derivative.
 *   SLIP_±  g0 = v (speed reversal), g1 = distance to the rigid stop ahead (or 1 without stops)
 *   STICK   g0 = F - F_lim, g1 = F + F_lim, F_lim = F_s + F_x (breakaway, both ways)
 *   AT_LO   g0 = F - F_lim (leaves the low stop when pushed away beyond static friction), g1 = 1
 *   AT_HI   g0 = F + F_lim, g1 = 1
 */
#ifndef PNEU_MECH_BODY_H
#define PNEU_MECH_BODY_H

typedef enum pneu_body_mode {
  PNEU_BODY_STICK = 0,
  PNEU_BODY_SLIP_POS = 1,
  PNEU_BODY_SLIP_NEG = 2,
  PNEU_BODY_AT_LO = 3,
  PNEU_BODY_AT_HI = 4
} pneu_body_mode;

typedef struct pneu_body {
  double mass;      /* [kg] */
  double k_visc;    /* [N·s/m] */
  double F_coulomb; /* [N] kinetic friction */
  double F_static;  /* [N] breakaway friction, >= F_coulomb */
  double x_lo;      /* [m] low rigid stop (if rigid) */
  double x_hi;      /* [m] high rigid stop (if rigid) */
  int rigid;        /* 1: rigid stops at x_lo, x_hi; 0: none (compliant stops are part of F) */
} pneu_body;

/** Acceleration [m/s²] in mode `mode`. */
double pneu_body_accel(const pneu_body *b, int mode, double v, double F, double F_x);

/** Friction force on the body [N] (signed, along +x): ∓(F_c + F_x) while slipping; while held,
 * the force that balances F. */
double pneu_body_friction(const pneu_body *b, int mode, double F, double F_x);

/** The two event indicators of mode `mode` (see file comment). */
/** Event indicators per body (pneu_body_roots): breakaway/stick and the stop or reversal. */
#define PNEU_BODY_NROOTS 2

void pneu_body_roots(const pneu_body *b, int mode, double x, double v, double F, double F_x,
                     double g[2]);

/**
 * New mode after indicator `which` (0 or 1) of mode `mode` crossed zero. May set *x (onto a
 * stop) and *v (to 0). Returns the new mode (possibly unchanged).
 */
int pneu_body_transition(const pneu_body *b, int mode, int which, double *x, double *v, double F,
                         double F_x);

/** [N] how much more force a body at rest under force F could take and still stick:
 * F_static + F_x - |F| (>= 0 it sticks, < 0 it slips: the rule of pneu_body_rest_mode). */
double pneu_body_hold_margin(const pneu_body *b, double F, double F_x);

/** Mode of a body at rest at x with force F: stuck, at a stop, or slipping. */
int pneu_body_rest_mode(const pneu_body *b, double x, double F, double F_x);

/** Name of a mode, the one set of words of the event log and the failure messages ("stuck",
 * "sliding +x", "sliding -x", "at its low stop", "at its high stop"); "?" if out of range. */
const char *pneu_body_mode_name(int mode);

/** 1 if the mode has v = 0 held (stick or at a stop). */
static inline int pneu_body_is_held(int mode) {
  return mode == PNEU_BODY_STICK || mode == PNEU_BODY_AT_LO || mode == PNEU_BODY_AT_HI;
}

#endif
