/*
 * The solver layer: SUNDIALS adapters and the event loop (SUNDIALS types stay in this file).
 *
 *   CVODE  variable-order BDF, Newton iteration, dense direct linear solver (the system is stiff:
 *          jet-sensor lines of ~2e-7 m³ beside litre-size chambers)
 *   ARKODE ERKStep with the Dormand–Prince 5(4) table (the article's variable-step Runge–Kutta)
 *
 * Every mode switch is an event indicator of the circuit (pneu_circuit_roots) located by the
 * solver's root finder; at a root the circuit applies the switch (pneu_circuit_handle), and the
 * integrator is restarted from the located time and (projected) state — the pattern of
 * SUNDIALS' cvRocket_dns example. Absolute tolerances are atol times each state's scale.
 *
 * The two integrators sit behind one table (backend, backends[]): the event loop, the failure
 * messages and the statistics never ask which one runs. Every SUNDIALS call's return value is
 * checked (the destructors' only where there is nothing to do about it), and pneu_sim_run has
 * one exit that fills the statistics and the time reached, success or failure.
 *
 * Effort is bounded: sim.max_steps is a budget of solver steps for the whole run (all segments
 * between events together). Before each integrator call its per-call step limit is set to what
 * is left, so CVODE/ARKODE stop with TOO_MUCH_WORK when the budget is used up; together with the
 * event limits below no run can go on forever. Every failure's message names the time, the
 * solver's reason, the drive's modes and the state vector with names and units.
 *
 * A state leaving its physical domain (solve/domain.h: pressures in (0, 100 p_м), temperatures
 * > 0, the carriage within the stops plus the dead lengths) ends the run the same way, naming
 * the bound: each bound is an event indicator after the circuit's, and the state set at the
 * start or by an event's projection is checked directly (check_domain).
 */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <arkode/arkode_erkstep.h>
#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include "circuit/circuit.h"
#include "circuit/jacobian.h"
#include "pneudrive/sim.h"
#include "solve/domain.h"
#include "solve/sim_internal.h"
#ifdef PNEU_FAST_KERNELS
#include "solve/fast_kernels.h"
#endif

#define MAX_EVENTS_PER_RUN 20000
#define MAX_EVENTS_AT_ONE_TIME 200
#define CVODE_STEPS_PER_CALL 200000L  /* per-call step limits without a budget (sim.max_steps 0) */
#define ERK_STEPS_PER_CALL 2000000L

struct pneu_sim {
  pneu_circuit c;
  SUNContext ctx;
  N_Vector y;
  N_Vector abstol;
  N_Vector ys;           /* the state at an output instant of the dwell (pneu_sim_run) */
  void *mem;
  SUNMatrix A;
  SUNLinearSolver LS;
  int solver;                      /* pneu_solver */
  const struct backend *B;         /* backends[solver] */
  int counted;                     /* this segment's counters are in acc (collect_stats) */
  int fast;                        /* fast kernels in place of SUNDIALS' own (PNEU_FAST_KERNELS) */
  int level, brake_type, n_states, n_roots; /* layout key (n_roots: as given to RootInit) */
  int rhs_bad;           /* RHS produced a non-finite value */
  char sundials_msg[256];
  pneu_stats acc;
  pneu_domain dom;       /* physical bounds of the state; indicators after the circuit's */
  double air_t, air_in, air_out; /* the air balance's last point and its flows (right limits) */
  double jac[PNEU_MAX_STATES * PNEU_MAX_STATES]; /* row-major analytic Jacobian (jac_cb) */
  double step_t_event;   /* stepping (pneu_sim_step_to): time of the last located event */
  long step_events_here; /* and the events located at that time */
};


static int rhs_cb(sunrealtype t, N_Vector y, N_Vector ydot, void *ud) {
  pneu_sim *s = ud;
  const double *yy = N_VGetArrayPointer(y);
  double *yd = N_VGetArrayPointer(ydot);
  pneu_circuit_rhs(&s->c, t, yy, yd);
  for (int i = 0; i < s->c.L.n; ++i)
    if (!isfinite(yd[i])) {
      s->rhs_bad = 1;
      return 1; /* recoverable: the solver retries with a smaller step */
    }
  return 0;
}

/* Analytic Jacobian (src/circuit/jacobian.c) into CVODE's dense (column-major) matrix. */
static int jac_cb(sunrealtype t, N_Vector y, N_Vector fy, SUNMatrix J, void *ud, N_Vector tmp1,
                  N_Vector tmp2, N_Vector tmp3) {
  pneu_sim *s = ud;
  (void)fy;
  (void)tmp1;
  (void)tmp2;
  (void)tmp3;
  const int n = s->c.L.n;
  pneu_circuit_jacobian(&s->c, t, N_VGetArrayPointer(y), s->jac);
  for (int j = 0; j < n; ++j) {
    sunrealtype *col = SM_COLUMN_D(J, j);
    for (int i = 0; i < n; ++i) {
      col[i] = s->jac[i * n + j];
      if (!isfinite(col[i])) return 1; /* recoverable: the solver retries with a smaller step */
    }
  }
  return 0;
}

static int roots_cb(sunrealtype t, N_Vector y, sunrealtype *g, void *ud) {
  pneu_sim *s = ud;
  pneu_circuit_roots(&s->c, t, N_VGetArrayPointer(y), g);
  pneu_domain_roots(&s->dom, N_VGetArrayPointer(y), g + s->c.nroots);
  return 0;
}

static void err_cb(int code, const char *module, const char *function, char *msg, void *ud) {
  pneu_sim *s = ud;
  (void)code;
  snprintf(s->sundials_msg, sizeof s->sundials_msg, "%s/%s: %s", module, function, msg);
}

/* ---- the two integrators behind one table ------------------------------------------------- */

/*
 * What the event loop needs of an integrator. Every function returns the SUNDIALS flag of the
 * call (negative: failure) and is checked by its caller; the CVODE and ARKODE ERKStep entries
 * below are thin adapters, so the rest of this file never asks which solver runs.
 */
typedef struct backend {
  const char *key;       /* "bdf", "rk45": pneu_solver_name, sim.solver */
  const char *name;      /* "CVODE", "ARKODE": names the integrator in messages */
  long steps_per_call;   /* per-call step limit without a budget (sim.max_steps 0) */
  int (*create)(pneu_sim *s); /* integrator, linear solver, Jacobian, roots; flags as below */
  void (*destroy)(void **mem);
  int (*tolerances)(pneu_sim *s);  /* rtol and the abstol vector */
  int (*max_step)(void *mem, double h); /* h <= 0: unlimited */
  int (*max_num_steps)(void *mem, long n);
  int (*reinit)(pneu_sim *s, double t);
  int (*evolve)(void *mem, double tout, N_Vector y, double *t); /* to tout (or a root) */
  int (*step)(void *mem, double tout, N_Vector y, double *t);   /* one internal step */
  int (*dky)(void *mem, double t, N_Vector y); /* the interpolant at t within the last step */
  int (*root_info)(void *mem, int *rootsfound);
  int (*num_steps)(void *mem, long *n);
  int (*add_stats)(void *mem, pneu_stats *acc); /* add the counters since the last restart */
  char *(*flag_name)(long flag);                /* malloc'd, may be NULL */
} backend;

/* Setup calls that fail return this (the SUNDIALS message, if any, is in s->sundials_msg). */
#define SETUP_FAILED (-1000)

/* CVODE: variable-order BDF, Newton, dense LU; the analytic Jacobian for the article's thermal
 * models (the energy balance's T states use CVODE's difference quotients). */
static int cv_create(pneu_sim *s) {
  const int n = s->c.L.n;
  const pneu_sim_params *sp = &s->c.p.sim;
  int rc;
  if (!(s->mem = CVodeCreate(CV_BDF, s->ctx))) return SETUP_FAILED;
  if ((rc = CVodeSetErrHandlerFn(s->mem, err_cb, s)) < 0 ||
      (rc = CVodeInit(s->mem, rhs_cb, 0.0, s->y)) < 0 || (rc = CVodeSetUserData(s->mem, s)) < 0 ||
      (rc = CVodeSVtolerances(s->mem, sp->rtol, s->abstol)) < 0)
    return rc;
  s->A = SUNDenseMatrix(n, n, s->ctx);
  s->LS = SUNLinSol_Dense(s->y, s->A, s->ctx);
  if (!s->A || !s->LS) return SETUP_FAILED;
#ifdef PNEU_FAST_KERNELS
  if (s->fast) {
    pneu_fast_dense_matrix(s->A);
    pneu_fast_dense_solver(s->LS);
  }
#endif
  const int analytic = s->c.p.gas.thermal != PNEU_THERMAL_ENERGY;
  if ((rc = CVodeSetLinearSolver(s->mem, s->LS, s->A)) < 0 ||
      (analytic && (rc = CVodeSetJacFn(s->mem, jac_cb)) < 0) ||
      (rc = CVodeRootInit(s->mem, s->c.nroots + s->dom.nroots, roots_cb)) < 0 ||
      (rc = CVodeSetMaxNumSteps(s->mem, CVODE_STEPS_PER_CALL)) < 0 ||
      (rc = CVodeSetNoInactiveRootWarn(s->mem)) < 0 ||
      (sp->max_step > 0 && (rc = CVodeSetMaxStep(s->mem, sp->max_step)) < 0))
    return rc;
  return 0;
}
static void cv_destroy(void **mem) { CVodeFree(mem); }
static int cv_tolerances(pneu_sim *s) {
  return CVodeSVtolerances(s->mem, s->c.p.sim.rtol, s->abstol);
}
static int cv_max_step(void *mem, double h) { return CVodeSetMaxStep(mem, h > 0 ? h : 0.0); }
static int cv_max_num_steps(void *mem, long n) { return CVodeSetMaxNumSteps(mem, n); }
static int cv_reinit(pneu_sim *s, double t) { return CVodeReInit(s->mem, t, s->y); }
static int cv_evolve(void *mem, double tout, N_Vector y, double *t) {
  return CVode(mem, tout, y, t, CV_NORMAL);
}
static int cv_step(void *mem, double tout, N_Vector y, double *t) {
  return CVode(mem, tout, y, t, CV_ONE_STEP);
}
static int cv_dky(void *mem, double t, N_Vector y) { return CVodeGetDky(mem, t, 0, y); }
static int cv_root_info(void *mem, int *rootsfound) { return CVodeGetRootInfo(mem, rootsfound); }
static int cv_num_steps(void *mem, long *n) { return CVodeGetNumSteps(mem, n); }
static int cv_add_stats(void *mem, pneu_stats *a) {
  long st = 0, fe = 0, fels = 0, je = 0, ls = 0, ef = 0, ni = 0, nf = 0, ge = 0;
  int rc;
  if ((rc = CVodeGetNumSteps(mem, &st)) < 0 || (rc = CVodeGetNumRhsEvals(mem, &fe)) < 0 ||
      (rc = CVodeGetNumLinRhsEvals(mem, &fels)) < 0 || (rc = CVodeGetNumJacEvals(mem, &je)) < 0 ||
      (rc = CVodeGetNumLinSolvSetups(mem, &ls)) < 0 ||
      (rc = CVodeGetNumErrTestFails(mem, &ef)) < 0 ||
      (rc = CVodeGetNumNonlinSolvIters(mem, &ni)) < 0 ||
      (rc = CVodeGetNumNonlinSolvConvFails(mem, &nf)) < 0 || (rc = CVodeGetNumGEvals(mem, &ge)) < 0)
    return rc;
  a->steps += st;
  a->rhs_evals += fe + fels;
  a->jac_evals += je;
  a->lin_setups += ls;
  a->err_fails += ef;
  a->nl_iters += ni;
  a->nl_fails += nf;
  a->root_evals += ge;
  return 0;
}

/* ARKODE ERKStep with the Dormand–Prince 5(4) table. */
static int erk_create(pneu_sim *s) {
  const pneu_sim_params *sp = &s->c.p.sim;
  int rc;
  if (!(s->mem = ERKStepCreate(rhs_cb, 0.0, s->y, s->ctx))) return SETUP_FAILED;
  if ((rc = ERKStepSetErrHandlerFn(s->mem, err_cb, s)) < 0 ||
      (rc = ERKStepSetUserData(s->mem, s)) < 0 ||
      (rc = ERKStepSetTableNum(s->mem, ARKODE_DORMAND_PRINCE_7_4_5)) < 0 ||
      (rc = ERKStepSVtolerances(s->mem, sp->rtol, s->abstol)) < 0 ||
      (rc = ERKStepRootInit(s->mem, s->c.nroots + s->dom.nroots, roots_cb)) < 0 ||
      (rc = ERKStepSetMaxNumSteps(s->mem, ERK_STEPS_PER_CALL)) < 0 ||
      (rc = ERKStepSetNoInactiveRootWarn(s->mem)) < 0 ||
      (sp->max_step > 0 && (rc = ERKStepSetMaxStep(s->mem, sp->max_step)) < 0))
    return rc;
  return 0;
}
static void erk_destroy(void **mem) { ERKStepFree(mem); }
static int erk_tolerances(pneu_sim *s) {
  return ERKStepSVtolerances(s->mem, s->c.p.sim.rtol, s->abstol);
}
static int erk_max_step(void *mem, double h) { return ERKStepSetMaxStep(mem, h > 0 ? h : 0.0); }
static int erk_max_num_steps(void *mem, long n) { return ERKStepSetMaxNumSteps(mem, n); }
static int erk_reinit(pneu_sim *s, double t) { return ERKStepReInit(s->mem, rhs_cb, t, s->y); }
static int erk_evolve(void *mem, double tout, N_Vector y, double *t) {
  return ERKStepEvolve(mem, tout, y, t, ARK_NORMAL);
}
static int erk_step(void *mem, double tout, N_Vector y, double *t) {
  return ERKStepEvolve(mem, tout, y, t, ARK_ONE_STEP);
}
static int erk_dky(void *mem, double t, N_Vector y) { return ERKStepGetDky(mem, t, 0, y); }
static int erk_root_info(void *mem, int *rootsfound) { return ERKStepGetRootInfo(mem, rootsfound); }
static int erk_num_steps(void *mem, long *n) { return ERKStepGetNumSteps(mem, n); }
static int erk_add_stats(void *mem, pneu_stats *a) {
  long st = 0, fe = 0, ef = 0, ge = 0;
  int rc;
  if ((rc = ERKStepGetNumSteps(mem, &st)) < 0 || (rc = ERKStepGetNumRhsEvals(mem, &fe)) < 0 ||
      (rc = ERKStepGetNumErrTestFails(mem, &ef)) < 0 || (rc = ERKStepGetNumGEvals(mem, &ge)) < 0)
    return rc;
  a->steps += st;
  a->rhs_evals += fe;
  a->err_fails += ef;
  a->root_evals += ge;
  return 0;
}

/* CV_ROOT_RETURN == ARK_ROOT_RETURN == 2 and CV_TOO_MUCH_WORK == ARK_TOO_MUCH_WORK == -1: the
 * loop tests the return flags of both with one name. */
_Static_assert(CV_ROOT_RETURN == ARK_ROOT_RETURN && CV_TOO_MUCH_WORK == ARK_TOO_MUCH_WORK &&
                   CV_SUCCESS == ARK_SUCCESS,
               "CVODE and ARKODE return flags differ");

static const backend backends[] = {
    [PNEU_SOLVER_BDF] = {"bdf", "CVODE", CVODE_STEPS_PER_CALL, cv_create, cv_destroy,
                         cv_tolerances, cv_max_step, cv_max_num_steps, cv_reinit, cv_evolve,
                         cv_step, cv_dky, cv_root_info, cv_num_steps, cv_add_stats, CVodeGetReturnFlagName},
    [PNEU_SOLVER_RK45] = {"rk45", "ARKODE", ERK_STEPS_PER_CALL, erk_create, erk_destroy,
                          erk_tolerances, erk_max_step, erk_max_num_steps, erk_reinit, erk_evolve,
                          erk_step, erk_dky, erk_root_info, erk_num_steps, erk_add_stats, ERKStepGetReturnFlagName},
};

/* ---- building and running ---------------------------------------------------------------- */

const char *pneu_solver_name(pneu_solver s) {
  return backends[s == PNEU_SOLVER_RK45 ? PNEU_SOLVER_RK45 : PNEU_SOLVER_BDF].key;
}

static void free_solver(pneu_sim *s) {
  if (s->mem) s->B->destroy(&s->mem);
  /* the destructors' flags: nothing to do about a failure while freeing */
  if (s->LS) (void)SUNLinSolFree(s->LS);
  if (s->A) SUNMatDestroy(s->A);
  if (s->y) N_VDestroy(s->y);
  if (s->abstol) N_VDestroy(s->abstol);
  if (s->ys) N_VDestroy(s->ys);
  s->mem = NULL;
  s->LS = NULL;
  s->A = NULL;
  s->y = s->abstol = s->ys = NULL;
}

/* "solver setup failed: WHAT: FLAG_NAME (SUNDIALS' message)". */
static pneu_status fail_setup(pneu_sim *s, pneu_error *err, const char *what, int flag) {
  char *name = flag == SETUP_FAILED ? NULL : s->B->flag_name(flag);
  pneu_error_set(err, PNEU_ESOLVER, "solver setup failed: %s%s%s%s%s", what, name ? ": " : "",
                 name ? name : (flag == SETUP_FAILED ? ": out of memory or bad input" : ""),
                 s->sundials_msg[0] ? ": " : "", s->sundials_msg);
  free(name);
  return PNEU_ESOLVER;
}

static void set_tolerances(pneu_sim *s) {
  double *a = N_VGetArrayPointer(s->abstol);
  for (int i = 0; i < s->c.L.n; ++i) a[i] = s->c.p.sim.atol * s->c.scale[i];
}

static pneu_status build_solver(pneu_sim *s, pneu_error *err) {
  const int n = s->c.L.n;
  s->solver = s->c.p.sim.solver == PNEU_SOLVER_RK45 ? PNEU_SOLVER_RK45 : PNEU_SOLVER_BDF;
  s->B = &backends[s->solver];
  s->level = s->c.p.control.level;
  s->brake_type = pneu_circuit_brake(&s->c)->type;
  s->n_states = s->c.L.n;
  s->n_roots = s->c.nroots + s->dom.nroots;
  s->y = N_VNew_Serial(n, s->ctx);
  s->abstol = N_VNew_Serial(n, s->ctx);
  s->ys = N_VNew_Serial(n, s->ctx);
  if (!s->y || !s->abstol || !s->ys)
    return pneu_error_set(err, PNEU_ENOMEM, "out of memory (N_Vector)");
#ifdef PNEU_FAST_KERNELS
  if (s->fast) {
    pneu_fast_nvector(s->y); /* before any clone: the solver's vectors inherit the kernels */
    pneu_fast_nvector(s->abstol);
  }
#endif
  N_VConst(0.0, s->y);
  set_tolerances(s);
  const int rc = s->B->create(s);
  return rc < 0 ? fail_setup(s, err, s->B->name, rc) : PNEU_OK;
}

pneu_status pneu_sim_create(pneu_sim **out, const pneu_params *p, pneu_error *err) {
  *out = NULL;
  pneu_status st = pneu_params_validate(p, err);
  if (st) return st;
  pneu_sim *s = calloc(1, sizeof *s);
  if (!s) return pneu_error_set(err, PNEU_ENOMEM, "out of memory");
  if (SUNContext_Create(NULL, &s->ctx) < 0) {
    free(s);
    return pneu_error_set(err, PNEU_ESOLVER, "SUNContext_Create failed");
  }
  pneu_circuit_init(&s->c, p);
  s->fast = pneu_sim_fast_kernels_built();
  pneu_domain_init(&s->dom, &s->c);
  st = build_solver(s, err);
  if (st) {
    pneu_sim_destroy(s);
    return st;
  }
  *out = s;
  return PNEU_OK;
}

int pneu_sim_fast_kernels_built(void) {
#ifdef PNEU_FAST_KERNELS
  return 1;
#else
  return 0;
#endif
}

pneu_status pneu_sim_use_fast_kernels(pneu_sim *s, int on, pneu_error *err) {
  if (on && !pneu_sim_fast_kernels_built())
    return pneu_error_set(err, PNEU_EINVAL, "the library is built without the fast kernels "
                          "(PNEU_FAST_KERNELS=OFF)");
  s->fast = on != 0;
  free_solver(s);
  return build_solver(s, err);
}

pneu_status pneu_sim_set_params(pneu_sim *s, const pneu_params *p, pneu_error *err) {
  pneu_status st = pneu_params_validate(p, err);
  if (st) return st;
  pneu_circuit_init(&s->c, p);
  const int n_bounds = s->dom.n;
  if (pneu_domain_init(&s->dom, &s->c) == n_bounds && (int)p->control.level == s->level &&
      (int)pneu_circuit_brake(&s->c)->type == s->brake_type && s->c.L.n == s->n_states &&
      s->c.nroots + s->dom.nroots == s->n_roots && p->sim.solver == s->solver) {
    /* same layout (the energy balance always adds states), so the same Jacobian choice; the
       root count too (a control strategy or a check valve changes it without a state) */
    set_tolerances(s);
    int rc;
    if ((rc = s->B->max_step(s->mem, p->sim.max_step)) < 0)
      return fail_setup(s, err, "maximum step", rc);
    if ((rc = s->B->tolerances(s)) < 0) return fail_setup(s, err, "tolerances", rc);
    return PNEU_OK;
  }
  free_solver(s);
  return build_solver(s, err);
}

void pneu_sim_destroy(pneu_sim *s) {
  if (!s) return;
  free_solver(s);
  if (s->ctx) (void)SUNContext_Free(&s->ctx); /* nothing to do about a failure while freeing */
  free(s);
}

/* Add the integrator's counters (reset by every ReInit) to the accumulated statistics, once per
 * segment between restarts. */
static int collect_stats(pneu_sim *s) {
  if (s->counted) return 0;
  const int rc = s->B->add_stats(s->mem, &s->acc);
  if (rc >= 0) s->counted = 1;
  return rc;
}

/* Restart the integrator at (t, s->y): the segment's counters first. */
static int reinit(pneu_sim *s, double t) {
  int rc = collect_stats(s);
  if (rc >= 0 && (rc = s->B->reinit(s, t)) >= 0) s->counted = 0;
  return rc;
}

static const char *phase_name(int phase) {
  static const char *names[] = {"?", "A (accelerate)", "B (slow down)", "C (supply and drain closed)",
                                "D (brake)", "stopped"};
  return phase >= 1 && phase <= 5 ? names[phase] : names[0];
}

/* Steps taken in this run: finished segments (s->acc, summed at each restart) and the current. */
static int steps_used(pneu_sim *s, long *used) {
  long v = 0;
  const int rc = s->counted ? 0 : s->B->num_steps(s->mem, &v);
  *used = s->acc.steps + v;
  return rc;
}

/*
 * "CVODE failed at t = ... s: REASON; drive in phase ..., carriage ..., brake ...; state: x = ...
 * m, v = ... m/s, ..." -- the time, the solver's reason, the modes and the named state with units.
 */
static pneu_status solver_failure(pneu_sim *s, double t, const char *reason, pneu_error *err) {
  const pneu_modes *m = &s->c.m;
  char state[768];
  size_t used = 0;
  const double *y = N_VGetArrayPointer(s->y);
  for (int i = 0; i < s->c.L.n && used < sizeof state; ++i)
    used += (size_t)snprintf(state + used, sizeof state - used, "%s%s = %.6g %s", i ? ", " : "",
                             s->c.state_name[i], y[i], s->c.state_unit[i]);
  pneu_error_set(err, PNEU_ESOLVER,
                 "%s failed at t = %.9g s: %s%s%s%s; drive in phase %s, carriage %s%s, brake %s; "
                 "state: %s",
                 s->B->name, t, reason,
                 s->sundials_msg[0] ? " (" : "", s->sundials_msg, s->sundials_msg[0] ? ")" : "",
                 phase_name(m->plc.phase), pneu_body_mode_name(m->body[0]),
                 m->contact[0] < 0 ? " on the low end stop" : m->contact[0] > 0 ? " on the high end stop" : "",
                 m->alpha[0] ? "engaged" : "released", state);
  if (s->rhs_bad && strlen(err->message) + 40 < sizeof err->message)
    strcat(err->message, "; the derivatives were not finite");
  for (char *c = err->message; *c; ++c) /* SUNDIALS' text: keep the message on one line */
    if ((unsigned char)*c < 0x20) *c = ' ';
  return PNEU_ESOLVER;
}

/* Failure of a SUNDIALS call `what` (NULL: the integrator's step) with return flag `flag`. */
static pneu_status flag_failure(pneu_sim *s, double t, const char *what, int flag,
                                pneu_error *err) {
  char *name = s->B->flag_name(flag);
  char reason[200];
  long budget = (long)s->c.p.sim.max_steps, used = 0;
  /* the per-call limit is set to what is left: TOO_MUCH_WORK then means the budget is used up */
  if (!what && flag == CV_TOO_MUCH_WORK && budget > 0 && steps_used(s, &used) >= 0 &&
      used >= budget)
    snprintf(reason, sizeof reason, "%s, the step budget sim.max_steps = %ld is used up",
             name ? name : "?", budget);
  else
    snprintf(reason, sizeof reason, "%s%s%s", what ? what : "", what ? " failed: " : "",
             name ? name : "?");
  free(name);
  return solver_failure(s, t, reason, err);
}

/* Before each integrator call: the per-call step limit is what is left of the budget. */
static pneu_status limit_steps(pneu_sim *s, double t, pneu_error *err) {
  long budget = (long)s->c.p.sim.max_steps, left = s->B->steps_per_call, used = 0;
  int rc;
  if (budget > 0) {
    if ((rc = steps_used(s, &used)) < 0) return flag_failure(s, t, "step count", rc, err);
    left = budget - used;
    if (left <= 0) {
      char reason[120];
      snprintf(reason, sizeof reason, "the step budget sim.max_steps = %ld is used up", budget);
      s->sundials_msg[0] = '\0';
      return solver_failure(s, t, reason, err);
    }
  }
  if ((rc = s->B->max_num_steps(s->mem, left)) < 0)
    return flag_failure(s, t, "setting the step limit", rc, err);
  return PNEU_OK;
}

/*
 * The state's physical domain (solve/domain.h): with `found` (the root information of the
 * domain indicators at a located root) a bound whose indicator crossed; without, the state y
 * itself (at the start and after an event's projection). A broken bound ends the run with the
 * solver-failure diagnostics naming it.
 */
static pneu_status check_domain(pneu_sim *s, double t, const int *found, pneu_error *err) {
  int k = -1;
  if (found) {
    k = pneu_domain_crossed(&s->dom, N_VGetArrayPointer(s->y), found);
  } else {
    k = pneu_domain_broken(&s->dom, N_VGetArrayPointer(s->y));
  }
  if (k < 0) return PNEU_OK;
  char bound[192], reason[256];
  pneu_domain_describe(&s->dom, &s->c, k, bound, sizeof bound);
  snprintf(reason, sizeof reason, "the state left its physical domain, bound %s broken", bound);
  s->sundials_msg[0] = '\0';
  return solver_failure(s, t, reason, err);
}

/* The trace's columns follow the circuit's netlist (pneu_circuit_columns). */
static pneu_status set_columns(const pneu_sim *s, pneu_trace *tr, pneu_error *err) {
  pneu_column_info *cols = malloc((size_t)s->c.ncols * sizeof *cols);
  if (!cols) return pneu_error_set(err, PNEU_ENOMEM, "out of memory (trace columns)");
  const int n = pneu_circuit_columns(&s->c, cols, s->c.ncols);
  const pneu_status st = pneu_trace_set_columns(tr, cols, n);
  free(cols);
  if (st != PNEU_OK)
    return pneu_error_set(err, st, "trace columns: %s", st == PNEU_ENOMEM ? "out of memory"
                                                                           : "invalid table");
  return PNEU_OK;
}

int pneu_sim_columns(const pneu_sim *s, pneu_column_info *out, int max) {
  if (!s || !out || max <= 0) return s ? s->c.ncols : 0;
  return pneu_circuit_columns(&s->c, out, max);
}

static pneu_status record(pneu_sim *s, pneu_trace *tr, double t, pneu_error *err) {
  if (!tr) return PNEU_OK;
  if ((double)tr->rows >= s->c.p.sim.max_rows) /* t_end/dt_out was checked; events add rows */
    return pneu_error_set(err, PNEU_ELIMIT,
                          "the trace reached sim.max_rows = %.0f rows at t = %.9g s; raise "
                          "sim.max_rows or sim.dt_out",
                          s->c.p.sim.max_rows, t);
  double row[PNEU_COL_MAX];
  pneu_circuit_output(&s->c, t, N_VGetArrayPointer(s->y), row);
  if (pneu_trace_push(tr, row)) return pneu_error_set(err, PNEU_ENOMEM, "out of memory (trace)");
  return PNEU_OK;
}

/*
 * The air balance (pneu_result.air_kg, exhaust_kg), by the trapezoidal rule between the points
 * the loop stops at: air_step with the state at a new point before any switch there (the left
 * limit) adds the interval, air_restart after the switch takes the flows on from there.
 */
static void air_restart(pneu_sim *s, double t) {
  double m;
  pneu_circuit_air(&s->c, N_VGetArrayPointer(s->y), &s->air_in, &s->air_out, &m);
  s->air_t = t;
}
static void air_step(pneu_sim *s, pneu_result *res, double t) {
  double gi, go, m;
  pneu_circuit_air(&s->c, N_VGetArrayPointer(s->y), &gi, &go, &m);
  const double h = 0.5 * (t - s->air_t);
  res->air_kg += h * (s->air_in + gi);
  res->exhaust_kg += h * (s->air_out + go);
  s->air_t = t;
  s->air_in = gi;
  s->air_out = go;
}

/*
 * The dwell's check of the positioning (pneu_result.positioned, error_held, t_left_band): from
 * the stop on, x at every point the loop stops at (output instants, events); the first sample
 * beyond the band dates the exit by linear interpolation of |x - X| from the sample before.
 */
typedef struct dwell_check {
  double band, t_prev, d_prev; /* ±ΔL; the previous sample's time and |x - X| */
} dwell_check;

static void dwell_sample(dwell_check *dw, pneu_result *res, double t, double x) {
  const double e = x - res->x_target, d = fabs(e);
  if (!(d <= fabs(res->error_held))) res->error_held = e;
  if (d > dw->band && isnan(res->t_left_band))
    res->t_left_band =
        dw->d_prev > dw->band ? dw->t_prev
                              : dw->t_prev + (t - dw->t_prev) * (dw->band - dw->d_prev) /
                                                 (d - dw->d_prev);
  dw->t_prev = t;
  dw->d_prev = d;
}

static void dwell_start(dwell_check *dw, pneu_result *res, double band, double t, double x) {
  dw->band = band;
  dw->t_prev = t;
  dw->d_prev = fabs(x - res->x_target);
  res->error_held = x - res->x_target;
  if (dw->d_prev > band) res->t_left_band = t; /* at rest outside the band */
}

/* Stepping the dwell (pneu_sim_run): the state at output instant tk from the integrator's
 * interpolant, sampled as at a return there; at t_final into s->y, the run's end state. */
static int dwell_instant(pneu_sim *s, pneu_result *res, dwell_check *dw, double tk,
                         double t_final) {
  N_Vector yo = tk >= t_final ? s->y : s->ys;
  const int rc = s->B->dky(s->mem, tk, yo);
  if (rc < 0) return rc;
  const double *ya = N_VGetArrayPointer(yo);
  res->v_max = fmax(res->v_max, fabs(ya[pneu_circuit_cv(&s->c)]));
  dwell_sample(dw, res, tk, ya[pneu_circuit_cx(&s->c)]);
  return rc;
}

static pneu_status record_events(pneu_sim *s, pneu_trace *tr, pneu_result *res,
                                 const pneu_event *ev, int n, pneu_error *err) {
  for (int i = 0; i < n; ++i) {
    if (ev[i].kind == PNEU_EVENT_COMMAND) {
      /* t_cmd: A, B, C, D by the command's phase */
      const int k = ev[i].phase == PNEU_PHASE_SLOW     ? 1
                    : ev[i].phase == PNEU_PHASE_CLOSED ? 2
                    : ev[i].phase == PNEU_PHASE_BRAKE  ? 3
                                                       : 0;
      if (isnan(res->t_cmd[k])) res->t_cmd[k] = ev[i].t;
    } else if (ev[i].kind == PNEU_EVENT_STOPPED && isnan(res->t_cmd[4])) {
      res->t_cmd[4] = ev[i].t;
    }
    if (tr && pneu_trace_push_event(tr, &ev[i]))
      return pneu_error_set(err, PNEU_ENOMEM, "out of memory (events)");
  }
  s->acc.events += n > 0;
  return PNEU_OK;
}

pneu_status pneu_sim_run(pneu_sim *s, pneu_trace *tr, pneu_result *res, pneu_error *err) {
  pneu_circuit *c = &s->c;
  const backend *B = s->B;
  const pneu_sim_params *sp = &c->p.sim;
  double *y = N_VGetArrayPointer(s->y);
  pneu_event ev[PNEU_MAX_EVENTS_PER_STEP];
  int rootsfound[PNEU_MAX_ROOTS + PNEU_DOMAIN_MAX];
  pneu_status st = PNEU_OK;
  int rc;
  double t = 0.0, t_final = sp->t_end, t_last_event = -1.0;
  long k_out = 1, events = 0, events_here = 0;
  int held = 0; /* the stop is past: the dwell */
  int fresh = 1; /* the integrator was (re)started: its next call goes to an output instant */
  double t_seen = 0.0; /* stepping the dwell: the integrator's last return (roots checked to) */
  dwell_check dw = {0};

  memset(&s->acc, 0, sizeof s->acc);
  memset(res, 0, sizeof *res);
  for (int i = 0; i < 5; ++i) res->t_cmd[i] = NAN;
  res->t_cmd[0] = 0.0;
  res->t_stop = res->error_held = res->t_left_band = NAN;
  res->x_target = c->p.control.x_target;
  s->rhs_bad = 0;
  s->sundials_msg[0] = '\0';
  if (tr) {
    pneu_trace_clear(tr);
    if ((st = set_columns(s, tr, err))) goto done;
  }

  pneu_circuit_initial(c, y);
  pneu_event a = {.t = 0.0, .kind = PNEU_EVENT_COMMAND, .phase = PNEU_PHASE_ACCEL,
                  .x = y[pneu_circuit_cx(c)],
                  .v = 0.0};
  strcpy(a.what, "A: start, supply and drain open");
  if ((st = record_events(s, tr, res, &a, 1, err))) goto done;
  if ((rc = reinit(s, 0.0)) < 0) {
    st = flag_failure(s, 0.0, "restart (ReInit)", rc, err);
    goto done;
  }
  fresh = 1;
  memset(&s->acc, 0, sizeof s->acc); /* the restart counted the previous run's last segment */
  if ((st = check_domain(s, 0.0, NULL, err)) || (st = record(s, tr, 0.0, err))) goto done;
  if (tr) {
    pneu_circuit_air(c, y, &s->air_in, &s->air_out, &res->gas_kg[0]);
    s->air_t = 0.0;
  }

  while (t < t_final) {
    /* after the stop the dwell samples x at every output instant, with a trace or without */
    double tout = tr || held ? fmin((double)k_out * sp->dt_out, t_final) : t_final;
    if (tout <= t) { /* past this output instant (an event): on to the next after t */
      const long k = (long)floor(t / sp->dt_out) + 1;
      k_out = k > k_out ? k : k_out + 1;
      continue;
    }
    /* The dwell without a trace samples x (and v for v_max) at every output instant: there the
     * integrator takes one step per call and the instants it has passed are read from its
     * interpolant, the same values as a call to each instant gives (CVODE and ARKODE interpolate
     * with the same function), without a call and a root function evaluation per instant. The
     * step sequence is the same (only the first call after a restart uses tout, for its first
     * step: that one goes to the output instant as before); an event found in the dwell is
     * located on the whole step instead of the part up to the next instant (the same root
     * within the root finder's tolerance, ~1e-13 s). */
    const int stepping = held && !tr && !fresh;
    if (stepping && tout <= t_seen) {
      if ((rc = dwell_instant(s, res, &dw, tout, t_final)) < 0) {
        st = flag_failure(s, tout, "interpolating the dwell", rc, err);
        goto done;
      }
      t = tout;
      if (t >= (double)k_out * sp->dt_out) ++k_out;
      continue;
    }
    if ((st = limit_steps(s, t, err))) goto done;
    double t_ret = t;
    const int flag = stepping ? B->step(s->mem, tout, s->y, &t_ret)
                              : B->evolve(s->mem, tout, s->y, &t_ret);
    if (flag < 0) {
      st = flag_failure(s, t_ret, NULL, flag, err);
      t = t_ret;
      goto done;
    }
    fresh = 0;
    if (stepping) {
      t_seen = t_ret;
      if (flag != CV_ROOT_RETURN) continue; /* its output instants on the next turns */
      /* a root at t_ret: first the instants before it, then the root as after a call to it
       * (past the end, the root is never reached: the run ends at t_final as before) */
      double tk;
      while ((tk = fmin((double)k_out * sp->dt_out, t_final)) < t_ret) {
        if ((rc = dwell_instant(s, res, &dw, tk, t_final)) < 0) {
          st = flag_failure(s, tk, "interpolating the dwell", rc, err);
          goto done;
        }
        t = tk;
        if (tk >= t_final) goto done;
        if (tk >= (double)k_out * sp->dt_out) ++k_out;
      }
    }
    t = t_ret;
    res->v_max = fmax(res->v_max, fabs(y[pneu_circuit_cv(c)]));
    if (held) dwell_sample(&dw, res, t, y[pneu_circuit_cx(c)]);
    if (tr) air_step(s, res, t); /* before a switch at t: the left limit */
    if (flag != CV_ROOT_RETURN) {
      if ((st = record(s, tr, t, err))) goto done;
      if (t >= (double)k_out * sp->dt_out) ++k_out;
      continue;
    }
    if ((rc = B->root_info(s->mem, rootsfound)) < 0) {
      st = flag_failure(s, t, "reading the roots found", rc, err);
      goto done;
    }
    if ((st = check_domain(s, t, rootsfound + c->nroots, err))) goto done;
    int n = pneu_circuit_handle(c, t, y, rootsfound, ev);
    if ((st = record_events(s, tr, res, ev, n, err))) goto done;
    if ((st = check_domain(s, t, NULL, err))) goto done; /* after the projection */
    events_here = (t - t_last_event <= 1e-12 * fmax(1.0, t)) ? events_here + 1 : 0;
    t_last_event = t;
    if (++events > MAX_EVENTS_PER_RUN || events_here > MAX_EVENTS_AT_ONE_TIME) {
      char reason[120];
      snprintf(reason, sizeof reason, "event chattering, %ld events (%ld at this time)", events,
               events_here + 1);
      s->sundials_msg[0] = '\0';
      st = solver_failure(s, t, reason, err);
      goto done;
    }
    if (c->m.stopped && isnan(res->t_stop)) {
      res->t_stop = t;
      res->x_stop = y[pneu_circuit_cx(c)];
      res->valves_final = pneu_plc_final(&c->m.plc);
      const double dwell = c->p.control.dwell;
      t_final = dwell > sp->t_hold ? t + dwell : fmin(sp->t_end, t + sp->t_hold);
      held = 1;
      dwell_start(&dw, res, c->p.control.accuracy, t, y[pneu_circuit_cx(c)]);
    }
    if ((rc = reinit(s, t)) < 0) {
      st = flag_failure(s, t, "restart (ReInit)", rc, err);
      goto done;
    }
    fresh = 1;
    if (tr) air_restart(s, t); /* after it */
    if ((st = record(s, tr, t, err))) goto done;
  }

done: /* the one exit, success or failure: the statistics and the time reached */
  if ((rc = collect_stats(s)) < 0 && st == PNEU_OK)
    st = flag_failure(s, t, "reading the solver statistics", rc, err);
  res->stats = s->acc;
  res->t_end = t;
  if (st != PNEU_OK) return st;
  res->stopped = c->m.stopped;
  res->x_end = y[pneu_circuit_cx(c)];
  if (!res->stopped) res->x_stop = res->x_end;
  res->error = res->x_stop - res->x_target;
  res->positioned = res->stopped && res->valves_final && isnan(res->t_left_band);
  if (tr) {
    double gi, go;
    pneu_circuit_air(c, y, &gi, &go, &res->gas_kg[1]);
    res->return_air_kg = pneu_circuit_return_air(c, y);
    res->cycle_air_kg = res->air_kg + res->return_air_kg;
    res->cycle_exhaust_kg = res->exhaust_kg + res->gas_kg[1] + res->return_air_kg - res->gas_kg[0];
  } else {
    res->air_kg = res->exhaust_kg = res->gas_kg[0] = res->gas_kg[1] = NAN;
    res->return_air_kg = res->cycle_air_kg = res->cycle_exhaust_kg = NAN;
  }
  return PNEU_OK;
}

/* ---- stepping: the solver driven from outside (src/solve/step.c) ---------------------------- */

pneu_circuit *pneu_sim_circuit(pneu_sim *s) { return &s->c; }

double *pneu_sim_state(pneu_sim *s) { return N_VGetArrayPointer(s->y); }

void pneu_sim_stats(pneu_sim *s, pneu_stats *out) {
  *out = s->acc;
  long v = 0;
  if (!s->counted && s->B->num_steps(s->mem, &v) >= 0) out->steps += v;
}

pneu_status pneu_sim_step_restart(pneu_sim *s, double t, int first, pneu_error *err) {
  int rc;
  if (first) {
    s->rhs_bad = 0;
    s->sundials_msg[0] = '\0';
    s->step_t_event = -1.0;
    s->step_events_here = 0;
  }
  pneu_status st = check_domain(s, t, NULL, err);
  if (st) return st;
  if ((rc = reinit(s, t)) < 0) return flag_failure(s, t, "restart (ReInit)", rc, err);
  if (first) memset(&s->acc, 0, sizeof s->acc); /* the restart counted the previous segment */
  return PNEU_OK;
}

pneu_status pneu_sim_step_to(pneu_sim *s, double *t, double tout, pneu_sim_event_fn on_event,
                             void *ud, pneu_error *err) {
  pneu_circuit *c = &s->c;
  const backend *B = s->B;
  double *y = N_VGetArrayPointer(s->y);
  pneu_event ev[PNEU_MAX_EVENTS_PER_STEP];
  int rootsfound[PNEU_MAX_ROOTS + PNEU_DOMAIN_MAX];
  pneu_status st;
  int rc;
  while (*t < tout) {
    /* an interval below the integrator's resolution of time (it would refuse it: TOO_CLOSE) is
     * reached as it is; the state cannot change measurably in it */
    if (tout - *t <= 8.0 * DBL_EPSILON * fmax(fabs(*t), fabs(tout))) {
      *t = tout;
      break;
    }
    if ((rc = B->max_num_steps(s->mem, B->steps_per_call)) < 0)
      return flag_failure(s, *t, "setting the step limit", rc, err);
    const int flag = B->evolve(s->mem, tout, s->y, t);
    if (flag < 0) return flag_failure(s, *t, NULL, flag, err);
    if (flag != CV_ROOT_RETURN) {
      *t = tout; /* NORMAL mode: y interpolated at tout */
      break;
    }
    if ((rc = B->root_info(s->mem, rootsfound)) < 0)
      return flag_failure(s, *t, "reading the roots found", rc, err);
    if ((st = check_domain(s, *t, rootsfound + c->nroots, err))) return st;
    const int n = pneu_circuit_handle(c, *t, y, rootsfound, ev);
    s->acc.events += n > 0;
    if (on_event)
      for (int i = 0; i < n; ++i) on_event(ud, &ev[i]);
    if ((st = check_domain(s, *t, NULL, err))) return st;
    s->step_events_here =
        (*t - s->step_t_event <= 1e-12 * fmax(1.0, *t)) ? s->step_events_here + 1 : 0;
    s->step_t_event = *t;
    if (s->step_events_here > MAX_EVENTS_AT_ONE_TIME) {
      char reason[120];
      snprintf(reason, sizeof reason, "event chattering, %ld events at this time",
               s->step_events_here + 1);
      s->sundials_msg[0] = '\0';
      return solver_failure(s, *t, reason, err);
    }
    if ((rc = reinit(s, *t)) < 0) return flag_failure(s, *t, "restart (ReInit)", rc, err);
  }
  return PNEU_OK;
}
