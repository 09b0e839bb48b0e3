/*
 * The costate of the direct method's solution (src/solve/ocp_adjoint.c): λ' = -(∂f/∂y)ᵀλ
 * integrated backwards along a stored trajectory (src/solve/ocp_traj.h) from the first rest, with
 * the jump conditions of every located switch, for the terminal functions the direct method
 * uses; from it the gradients with respect to the command's variables and the switching
 * function σ(t) = ∂H/∂s.
 */
#ifndef PNEU_FIT_OCP_ADJOINT_H
#define PNEU_FIT_OCP_ADJOINT_H

#include "solve/ocp_traj.h"

/** The terminal functions at the first rest t_f (v falling to 0): the time t_f itself, the
 * position x(t_f), the holding margin m(y(t_f)) (pneu_ocp_margin). */
enum { OCP_F_TIME = 0, OCP_F_POS, OCP_F_MARGIN, OCP_NF };

/** λ of each terminal function at each sample of the trajectory: right limits lam (t_k+) and
 * left limits lam_left (t_k-; they differ at a state-triggered switch). */
typedef struct ocp_costate {
  int n, ns;
  double *lam, *lam_left; /* [(k·OCP_NF + f)·n + i] */
} ocp_costate;

PNEU_LAYER_API void pneu_ocp_costate_free(ocp_costate *cs);

/** Integrate the costates along tr (which ends at the first rest) for the drive of sim
 * (implicit Euler backwards on tr's samples; the Jacobian of src/circuit/jacobian.c). */
PNEU_LAYER_API pneu_status pneu_ocp_costate_solve(pneu_sim *sim, const ocp_traj *tr, ocp_costate *cs,
                              pneu_error *err);

/**
 * The gradients of the terminal functions with respect to the direct method's variables
 * z = (t0/tau, h_1..h_N/tau, s_1..s_N) of the rate command in q (control.profile: +1 from 0,
 * the rates s_k from profile.x[k]; the brake at control.t_brake): g[f·(2N+1) + j].
 *   ∂/∂s_k = ∫ σ dt over interval k where the spool moves at the rate s_k;
 *   ∂/∂τ of a command switch at τ = λ(τ)·(f(τ-) - f(τ+)) (H before less H after).
 */
PNEU_LAYER_API void pneu_ocp_costate_gradient(pneu_sim *sim, const ocp_traj *tr, const ocp_costate *cs,
                          const pneu_params *q, int N, double tau, double *g);

/** σ(t_k) = r·λ_u(t_k) of the combination Σ w[f]·λ_f at sample k (r the stepper's maximum rate,
 * λ_u the spool position's costate); *free: 1 if the spool moves there at a rate of the grid
 * (∂f/∂s = r), 0 where it stands at its stop or follows the brake command (∂f/∂s = 0). */
PNEU_LAYER_API double pneu_ocp_sigma(pneu_sim *sim, const ocp_traj *tr, const ocp_costate *cs, const double *w,
                 int k, int *free);

#endif
