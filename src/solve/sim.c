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
#include <math.h>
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
  void *mem;
  SUNMatrix A;
  SUNLinearSolver LS;
  int solver;
  int fast;                        /* fast kernels in place of SUNDIALS' own (PNEU_FAST_KERNELS) */
  int level, brake_type, n_states; /* layout key */
  int rhs_bad;           /* RHS produced a non-finite value */
  char sundials_msg[256];
  pneu_stats acc;
  pneu_domain dom;       /* physical bounds of the state; indicators after the circuit's */
  double jac[PNEU_MAX_STATES * PNEU_MAX_STATES]; /* row-major analytic Jacobian (jac_cb) */
};

const char *pneu_solver_name(pneu_solver s) { return s == PNEU_SOLVER_RK45 ? "rk45" : "bdf"; }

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
  pneu_domain_indicators(&s->dom, N_VGetArrayPointer(y), g + s->c.nroots);
  return 0;
}

static void err_cb(int code, const char *module, const char *function, char *msg, void *ud) {
  pneu_sim *s = ud;
  (void)code;
  snprintf(s->sundials_msg, sizeof s->sundials_msg, "%s/%s: %s", module, function, msg);
}

static void free_solver(pneu_sim *s) {
  if (s->mem) {
    if (s->solver == PNEU_SOLVER_BDF)
      CVodeFree(&s->mem);
    else
      ERKStepFree(&s->mem);
  }
  if (s->LS) SUNLinSolFree(s->LS);
  if (s->A) SUNMatDestroy(s->A);
  if (s->y) N_VDestroy(s->y);
  if (s->abstol) N_VDestroy(s->abstol);
  s->mem = NULL;
  s->LS = NULL;
  s->A = NULL;
  s->y = s->abstol = NULL;
}

static pneu_status fail_setup(pneu_sim *s, pneu_error *err, const char *what) {
  return pneu_error_set(err, PNEU_ESOLVER, "solver setup failed: %s%s%s", what,
                        s->sundials_msg[0] ? ": " : "", s->sundials_msg);
}

static void set_tolerances(pneu_sim *s) {
  double *a = N_VGetArrayPointer(s->abstol);
  for (int i = 0; i < s->c.L.n; ++i) a[i] = s->c.p.sim.atol * s->c.scale[i];
}

static pneu_status build_solver(pneu_sim *s, pneu_error *err) {
  const int n = s->c.L.n;
  const pneu_sim_params *sp = &s->c.p.sim;
  s->solver = sp->solver;
  s->level = s->c.p.control.level;
  s->brake_type = s->c.p.brake.type;
  s->n_states = s->c.L.n;
  s->y = N_VNew_Serial(n, s->ctx);
  s->abstol = N_VNew_Serial(n, s->ctx);
  if (!s->y || !s->abstol) return pneu_error_set(err, PNEU_ENOMEM, "out of memory (N_Vector)");
#ifdef PNEU_FAST_KERNELS
  if (s->fast) {
    pneu_fast_nvector(s->y); /* before any clone: the solver's vectors inherit the kernels */
    pneu_fast_nvector(s->abstol);
  }
#endif
  N_VConst(0.0, s->y);
  set_tolerances(s);
  if (s->solver == PNEU_SOLVER_BDF) {
    s->mem = CVodeCreate(CV_BDF, s->ctx);
    if (!s->mem) return fail_setup(s, err, "CVodeCreate");
    if (CVodeSetErrHandlerFn(s->mem, err_cb, s) < 0 || CVodeInit(s->mem, rhs_cb, 0.0, s->y) < 0 ||
        CVodeSetUserData(s->mem, s) < 0 || CVodeSVtolerances(s->mem, sp->rtol, s->abstol) < 0)
      return fail_setup(s, err, "CVodeInit");
    s->A = SUNDenseMatrix(n, n, s->ctx);
    s->LS = SUNLinSol_Dense(s->y, s->A, s->ctx);
    if (!s->A || !s->LS) return fail_setup(s, err, "dense linear solver");
#ifdef PNEU_FAST_KERNELS
    if (s->fast) {
      pneu_fast_dense_matrix(s->A);
      pneu_fast_dense_solver(s->LS);
    }
#endif
    /* the analytic Jacobian covers the article's thermal models; the energy balance (T states)
     * uses CVODE's difference quotients */
    const int analytic = s->c.p.gas.thermal != PNEU_THERMAL_ENERGY;
    if (CVodeSetLinearSolver(s->mem, s->LS, s->A) < 0 ||
        (analytic && CVodeSetJacFn(s->mem, jac_cb) < 0))
      return fail_setup(s, err, "dense linear solver");
    if (CVodeRootInit(s->mem, s->c.nroots + s->dom.n, roots_cb) < 0 ||
        CVodeSetMaxNumSteps(s->mem, CVODE_STEPS_PER_CALL) < 0 || CVodeSetNoInactiveRootWarn(s->mem) < 0)
      return fail_setup(s, err, "CVodeRootInit");
    if (sp->max_step > 0 && CVodeSetMaxStep(s->mem, sp->max_step) < 0)
      return fail_setup(s, err, "CVodeSetMaxStep");
  } else {
    s->mem = ERKStepCreate(rhs_cb, 0.0, s->y, s->ctx);
    if (!s->mem) return fail_setup(s, err, "ERKStepCreate");
    if (ERKStepSetErrHandlerFn(s->mem, err_cb, s) < 0 || ERKStepSetUserData(s->mem, s) < 0 ||
        ERKStepSetTableNum(s->mem, ARKODE_DORMAND_PRINCE_7_4_5) < 0 ||
        ERKStepSVtolerances(s->mem, sp->rtol, s->abstol) < 0 ||
        ERKStepRootInit(s->mem, s->c.nroots + s->dom.n, roots_cb) < 0 ||
        ERKStepSetMaxNumSteps(s->mem, ERK_STEPS_PER_CALL) < 0 || ERKStepSetNoInactiveRootWarn(s->mem) < 0)
      return fail_setup(s, err, "ERKStep setup");
    if (sp->max_step > 0 && ERKStepSetMaxStep(s->mem, sp->max_step) < 0)
      return fail_setup(s, err, "ERKStepSetMaxStep");
  }
  return PNEU_OK;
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
      (int)p->brake.type == s->brake_type && s->c.L.n == s->n_states && p->sim.solver == s->solver) {
    /* same layout (the energy balance always adds states), so the same Jacobian choice */
    set_tolerances(s);
    if (s->solver == PNEU_SOLVER_BDF) {
      CVodeSetMaxStep(s->mem, p->sim.max_step > 0 ? p->sim.max_step : 0.0);
      return CVodeSVtolerances(s->mem, p->sim.rtol, s->abstol) < 0 ? fail_setup(s, err, "tolerances")
                                                                   : PNEU_OK;
    }
    ERKStepSetMaxStep(s->mem, p->sim.max_step > 0 ? p->sim.max_step : 0.0);
    return ERKStepSVtolerances(s->mem, p->sim.rtol, s->abstol) < 0 ? fail_setup(s, err, "tolerances")
                                                                   : PNEU_OK;
  }
  free_solver(s);
  return build_solver(s, err);
}

void pneu_sim_destroy(pneu_sim *s) {
  if (!s) return;
  free_solver(s);
  if (s->ctx) SUNContext_Free(&s->ctx);
  free(s);
}

/* Add the integrator's counters (reset by every ReInit) to the accumulated statistics. */
static void collect_stats(pneu_sim *s) {
  long v = 0;
  if (s->solver == PNEU_SOLVER_BDF) {
    if (CVodeGetNumSteps(s->mem, &v) == 0) s->acc.steps += v;
    if (CVodeGetNumRhsEvals(s->mem, &v) == 0) s->acc.rhs_evals += v;
    if (CVodeGetNumLinRhsEvals(s->mem, &v) == 0) s->acc.rhs_evals += v;
    if (CVodeGetNumJacEvals(s->mem, &v) == 0) s->acc.jac_evals += v;
    if (CVodeGetNumLinSolvSetups(s->mem, &v) == 0) s->acc.lin_setups += v;
    if (CVodeGetNumErrTestFails(s->mem, &v) == 0) s->acc.err_fails += v;
    if (CVodeGetNumNonlinSolvIters(s->mem, &v) == 0) s->acc.nl_iters += v;
    if (CVodeGetNumNonlinSolvConvFails(s->mem, &v) == 0) s->acc.nl_fails += v;
    if (CVodeGetNumGEvals(s->mem, &v) == 0) s->acc.root_evals += v;
  } else {
    if (ERKStepGetNumSteps(s->mem, &v) == 0) s->acc.steps += v;
    if (ERKStepGetNumRhsEvals(s->mem, &v) == 0) s->acc.rhs_evals += v;
    if (ERKStepGetNumErrTestFails(s->mem, &v) == 0) s->acc.err_fails += v;
    if (ERKStepGetNumGEvals(s->mem, &v) == 0) s->acc.root_evals += v;
  }
}

static int reinit(pneu_sim *s, double t) {
  collect_stats(s);
  if (s->solver == PNEU_SOLVER_BDF) return CVodeReInit(s->mem, t, s->y);
  return ERKStepReInit(s->mem, rhs_cb, t, s->y);
}

static const char *phase_name(int phase) {
  static const char *names[] = {"?", "A (accelerate)", "B (slow down)", "C (supply and drain closed)",
                                "D (brake)", "stopped"};
  return phase >= 1 && phase <= 5 ? names[phase] : names[0];
}

static const char *body_mode_name(int mode) {
  static const char *names[] = {"stuck", "sliding +x", "sliding -x", "held at its low stop",
                                "held at its high stop"};
  return mode >= 0 && mode <= 4 ? names[mode] : "?";
}

/* Steps taken in this run: finished segments (s->acc, summed at each restart) and the current. */
static long steps_used(pneu_sim *s) {
  long v = 0;
  if (s->solver == PNEU_SOLVER_BDF)
    CVodeGetNumSteps(s->mem, &v);
  else
    ERKStepGetNumSteps(s->mem, &v);
  return s->acc.steps + v;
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
                 s->solver == PNEU_SOLVER_BDF ? "CVODE" : "ARKODE", t, reason,
                 s->sundials_msg[0] ? " (" : "", s->sundials_msg, s->sundials_msg[0] ? ")" : "",
                 phase_name(m->plc.phase), body_mode_name(m->carriage),
                 m->contact < 0 ? " on the low end stop" : m->contact > 0 ? " on the high end stop" : "",
                 m->alpha ? "engaged" : "released", state);
  if (s->rhs_bad && strlen(err->message) + 40 < sizeof err->message)
    strcat(err->message, "; the derivatives were not finite");
  for (char *c = err->message; *c; ++c) /* SUNDIALS' text: keep the message on one line */
    if ((unsigned char)*c < 0x20) *c = ' ';
  return PNEU_ESOLVER;
}

/* Failure of an integrator call with return flag `flag`. */
static pneu_status flag_failure(pneu_sim *s, double t, int flag, pneu_error *err) {
  char *name = s->solver == PNEU_SOLVER_BDF ? CVodeGetReturnFlagName(flag)
                                            : ERKStepGetReturnFlagName(flag);
  char reason[160];
  long budget = (long)s->c.p.sim.max_steps;
  /* CV_TOO_MUCH_WORK == ARK_TOO_MUCH_WORK == -1: the per-call limit, set to what is left */
  if (flag == CV_TOO_MUCH_WORK && budget > 0 && steps_used(s) >= budget)
    snprintf(reason, sizeof reason, "%s, the step budget sim.max_steps = %ld is used up",
             name ? name : "?", budget);
  else
    snprintf(reason, sizeof reason, "%s", name ? name : "?");
  free(name);
  return solver_failure(s, t, reason, err);
}

/* Before each integrator call: the per-call step limit is what is left of the budget. */
static pneu_status limit_steps(pneu_sim *s, double t, pneu_error *err) {
  long budget = (long)s->c.p.sim.max_steps, left;
  if (budget > 0) {
    left = budget - steps_used(s);
    if (left <= 0) {
      char reason[120];
      snprintf(reason, sizeof reason, "the step budget sim.max_steps = %ld is used up", budget);
      s->sundials_msg[0] = '\0';
      return solver_failure(s, t, reason, err);
    }
  } else {
    left = s->solver == PNEU_SOLVER_BDF ? CVODE_STEPS_PER_CALL : ERK_STEPS_PER_CALL;
  }
  int rc = s->solver == PNEU_SOLVER_BDF ? CVodeSetMaxNumSteps(s->mem, left)
                                        : ERKStepSetMaxNumSteps(s->mem, left);
  return rc < 0 ? solver_failure(s, t, "cannot set the step limit", err) : PNEU_OK;
}

/*
 * The state's physical domain (solve/domain.h): with `found` (the root information of the
 * domain indicators at a located root) a bound whose indicator crossed; without, the state y
 * itself (at the start and after an event's projection). A broken bound ends the run with the
 * solver-failure diagnostics naming it.
 */
static pneu_status check_domain(pneu_sim *s, double t, const int *found, pneu_result *res,
                                pneu_error *err) {
  int k = -1;
  if (found) {
    for (int i = 0; i < s->dom.n && k < 0; ++i)
      if (found[i]) k = i;
  } else {
    k = pneu_domain_broken(&s->dom, N_VGetArrayPointer(s->y));
  }
  if (k < 0) return PNEU_OK;
  char bound[192], reason[256];
  pneu_domain_describe(&s->dom, &s->c, k, bound, sizeof bound);
  snprintf(reason, sizeof reason, "the state left its physical domain, bound %s broken", bound);
  s->sundials_msg[0] = '\0';
  pneu_status st = solver_failure(s, t, reason, err);
  collect_stats(s);
  res->stats = s->acc;
  res->t_end = t;
  return st;
}

static pneu_status record(pneu_sim *s, pneu_trace *tr, double t, pneu_error *err) {
  if (!tr) return PNEU_OK;
  if ((double)tr->rows >= s->c.p.sim.max_rows) /* t_end/dt_out was checked; events add rows */
    return pneu_error_set(err, PNEU_ELIMIT,
                          "the trace reached sim.max_rows = %.0f rows at t = %.9g s; raise "
                          "sim.max_rows or sim.dt_out",
                          s->c.p.sim.max_rows, t);
  double row[PNEU_COL_COUNT];
  pneu_circuit_output(&s->c, t, N_VGetArrayPointer(s->y), row);
  if (pneu_trace_push(tr, row)) return pneu_error_set(err, PNEU_ENOMEM, "out of memory (trace)");
  return PNEU_OK;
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
  const pneu_sim_params *sp = &c->p.sim;
  double *y = N_VGetArrayPointer(s->y);
  pneu_event ev[PNEU_MAX_EVENTS_PER_STEP];
  int rootsfound[PNEU_MAX_ROOTS + PNEU_DOMAIN_MAX];
  pneu_status st = PNEU_OK;

  memset(&s->acc, 0, sizeof s->acc);
  memset(res, 0, sizeof *res);
  for (int i = 0; i < 5; ++i) res->t_cmd[i] = NAN;
  res->t_cmd[0] = 0.0;
  res->t_stop = NAN;
  res->x_target = c->p.control.x_target;
  s->rhs_bad = 0;
  s->sundials_msg[0] = '\0';
  if (tr) pneu_trace_clear(tr);

  pneu_circuit_initial(c, y);
  pneu_event a = {.t = 0.0, .kind = PNEU_EVENT_COMMAND, .phase = PNEU_PHASE_ACCEL, .x = y[c->L.x],
                  .v = 0.0};
  strcpy(a.what, "A: start, supply and drain open");
  if ((st = record_events(s, tr, res, &a, 1, err))) return st;
  if (reinit(s, 0.0) < 0) return solver_failure(s, 0.0, "restart (ReInit) failed", err);
  memset(&s->acc, 0, sizeof s->acc);
  if ((st = check_domain(s, 0.0, NULL, res, err))) return st;
  if ((st = record(s, tr, 0.0, err))) return st;

  double t = 0.0, t_final = sp->t_end, t_last_event = -1.0;
  long k_out = 1, events = 0, events_here = 0;
  res->v_max = 0.0;
  while (t < t_final) {
    double tout = tr ? fmin((double)k_out * sp->dt_out, t_final) : t_final;
    if (tout <= t) { /* past this output instant (an event): on to the next after t */
      const long k = (long)floor(t / sp->dt_out) + 1;
      k_out = k > k_out ? k : k_out + 1;
      continue;
    }
    int flag;
    if ((st = limit_steps(s, t, err))) {
      collect_stats(s);
      res->stats = s->acc;
      res->t_end = t;
      return st;
    }
    if (s->solver == PNEU_SOLVER_BDF)
      flag = CVode(s->mem, tout, s->y, &t, CV_NORMAL);
    else
      flag = ERKStepEvolve(s->mem, tout, s->y, &t, ARK_NORMAL);
    if (flag < 0) {
      st = flag_failure(s, t, flag, err);
      collect_stats(s);
      res->stats = s->acc;
      res->t_end = t;
      return st;
    }
    res->v_max = fmax(res->v_max, fabs(y[c->L.v]));
    if (flag == CV_ROOT_RETURN) { /* CV_ROOT_RETURN == ARK_ROOT_RETURN == 2 */
      if (s->solver == PNEU_SOLVER_BDF)
        CVodeGetRootInfo(s->mem, rootsfound);
      else
        ERKStepGetRootInfo(s->mem, rootsfound);
      if ((st = check_domain(s, t, rootsfound + c->nroots, res, err))) return st;
      int n = pneu_circuit_handle(c, t, y, rootsfound, ev);
      if ((st = record_events(s, tr, res, ev, n, err))) return st;
      if ((st = check_domain(s, t, NULL, res, err))) return st; /* after the projection */
      events_here = (t - t_last_event <= 1e-12 * fmax(1.0, t)) ? events_here + 1 : 0;
      t_last_event = t;
      if (++events > MAX_EVENTS_PER_RUN || events_here > MAX_EVENTS_AT_ONE_TIME) {
        char reason[120];
        snprintf(reason, sizeof reason, "event chattering, %ld events (%ld at this time)", events,
                 events_here + 1);
        s->sundials_msg[0] = '\0';
        st = solver_failure(s, t, reason, err);
        collect_stats(s);
        res->stats = s->acc;
        res->t_end = t;
        return st;
      }
      if (c->m.stopped && isnan(res->t_stop)) {
        res->t_stop = t;
        t_final = fmin(sp->t_end, t + sp->t_hold);
      }
      if (reinit(s, t) < 0) return solver_failure(s, t, "restart (ReInit) failed", err);
      if ((st = record(s, tr, t, err))) return st;
    } else {
      if ((st = record(s, tr, t, err))) return st;
      if (t >= (double)k_out * sp->dt_out) ++k_out;
    }
  }
  collect_stats(s);
  res->stats = s->acc;
  res->stopped = c->m.stopped;
  res->t_end = t;
  res->x_stop = y[c->L.x];
  res->error = res->x_stop - res->x_target;
  return PNEU_OK;
}
