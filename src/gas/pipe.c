/*
 * Friction of gas flow in a round pipe (include/pneudrive/gas.h), for the pneumatic lines
 * (src/circuit/line.c, docs/lines.md).
 *
 * Darcy friction factor by Churchill's correlation (S. W. Churchill, "Friction-factor equation
 * spans all fluid-flow regimes", Chemical Engineering 84(24), 1977, 91-92):
 *     f = 8·[(8/Re)^12 + (A + B)^(-3/2)]^(1/12)
 *     A = [2.457·ln(1/((7/Re)^0.9 + 0.27·ε/d))]^16,    B = (37530/Re)^16.
 * At low Re the first term dominates, f = 64/Re (Hagen-Poiseuille); at high Re, f follows the
 * Colebrook-White equation 1/sqrt(f) = -2 log10(ε/(3.7 d) + 2.51/(Re sqrt(f))) for smooth and
 * rough pipes (tests/test_line.c checks both, and that f is continuous through the transition
 * 2000 < Re < 4000, where it is an interpolation, not a measured law). One smooth expression,
 * so the line's friction has no regime switch inside the derivatives.
 *
 * Written as the ratio g = f·Re/64 = [1 + (Re/8)^12·(A + B)^(-3/2)]^(1/12), which is finite at
 * Re = 0 (g = 1) and evaluated in logarithms (A and B overflow a double for Re < 1e-2).
 */
#include <math.h>

#include "pneudrive/gas.h"

double pneu_pipe_friction_ratio(double Re, double rr) {
  if (!(Re > 1.0)) return 1.0; /* (Re/8)^12·(A + B)^-1.5 < 1e-10 here: g = 1 to double precision */
  if (rr < 0.0) rr = 0.0;
  const double s = pow(7.0 / Re, 0.9) + 0.27 * rr;
  const double lnA = 16.0 * log(fabs(2.457 * log(1.0 / s)));
  const double lnB = 16.0 * log(37530.0 / Re);
  const double hi = fmax(lnA, lnB), lo = fmin(lnA, lnB);
  const double ln_AB = hi + log1p(exp(lo - hi));
  const double lt = 12.0 * log(Re / 8.0) - 1.5 * ln_AB;
  /* g = (1 + e^lt)^(1/12); for large lt, e^(lt/12)·(1 + e^-lt)^(1/12) avoids the overflow */
  return lt > 30.0 ? exp(lt / 12.0) * pow(1.0 + exp(-lt), 1.0 / 12.0)
                   : pow(1.0 + exp(lt), 1.0 / 12.0);
}

double pneu_pipe_friction(double Re, double rr) {
  if (!(Re > 0.0)) return INFINITY;
  return 64.0 / Re * pneu_pipe_friction_ratio(Re, rr);
}
