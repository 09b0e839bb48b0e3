/* The servo positioning law: see src/control/servo.h and docs/robust.md. */
#include <math.h>

#include "control/servo.h"

double pneu_servo_law(const pneu_servo_params *sp, double e, double vm, double Fp, int *brake) {
  const int inside = fabs(e) <= sp->band;
  *brake = inside && fabs(vm) <= sp->speed;
  double u = sp->kp * e - sp->kv * vm - sp->kf * Fp;
  if (!inside) u += e > 0 ? sp->fc : -sp->fc;
  return u > 1.0 ? 1.0 : u < -1.0 ? -1.0 : u;
}
