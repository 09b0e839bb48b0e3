/*
 * The servo positioning law (control.strategy servo): state feedback on the measured position
 * error, the measured speed and the net pneumatic force, with friction compensation; sampled by
 * the proportional Р2's strategy (src/circuit/propvalve.c), which also applies the sensor's
 * noise and delay (control.fb.*).
 */
#ifndef PNEU_CONTROL_SERVO_H
#define PNEU_CONTROL_SERVO_H

#include "pneudrive/params.h"

/** The spool command u in [-1, 1] for the measured error e = X - x_m [m], speed v_m [m/s] and
 * net pneumatic force F_p = S·(P1 - P2) - F_ext [N]:
 *   u = sat(kp·e - kv·v_m - kf·F_p + fc·sign(e)), the fc term only while |e| > band;
 * *brake = 1 when |e| <= band and |v_m| <= speed (the controller's end: D, u = 0). */
double pneu_servo_law(const pneu_servo_params *sp, double e, double vm, double Fp, int *brake);

#endif
