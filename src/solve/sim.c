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
#include "pneudrive/sim.h"

#define MAX_EVENTS_PER_RUN 20000
#define MAX_EVENTS_AT_ONE_TIME 200

struct pneu_sim {
  pneu_circuit c;
  SUNContext ctx;
  N_Vector y;
  N_Vector abstol;
  void *mem;
  SUNMatrix A;
  SUNLinearSolver LS;
  int solver;
  int level, brake_type; /* layout key */
  int rhs_bad;           /* RHS produced a non-finite value */
  char sundials_msg[256];
  pneu_stats acc;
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

static int roots_cb(sunrealtype t, N_Vector y, sunrealtype *g, void *ud) {
  pneu_sim *s = ud;
  pneu_circuit_roots(&s->c, t, N_VGetArrayPointer(y), g);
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
  s->y = N_VNew_Serial(n, s->ctx);
  s->abstol = N_VNew_Serial(n, s->ctx);
  if (!s->y || !s->abstol) return pneu_error_set(err, PNEU_ENOMEM, "out of memory (N_Vector)");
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
    if (!s->A || !s->LS || CVodeSetLinearSolver(s->mem, s->LS, s->A) < 0)
      return fail_setup(s, err, "dense linear solver");
    if (CVodeRootInit(s->mem, s->c.nroots, roots_cb) < 0 ||
        CVodeSetMaxNumSteps(s->mem, 200000) < 0 || CVodeSetNoInactiveRootWarn(s->mem) < 0)
      return fail_setup(s, err, "CVodeRootInit");
    if (sp->max_step > 0 && CVodeSetMaxStep(s->mem, sp->max_step) < 0)
      return fail_setup(s, err, "CVodeSetMaxStep");
  } else {
    s->mem = ERKStepCreate(rhs_cb, 0.0, s->y, s->ctx);
    if (!s->mem) return fail_setup(s, err, "ERKStepCreate");
    if (ERKStepSetErrHandlerFn(s->mem, err_cb, s) < 0 || ERKStepSetUserData(s->mem, s) < 0 ||
        ERKStepSetTableNum(s->mem, ARKODE_DORMAND_PRINCE_7_4_5) < 0 ||
        ERKStepSVtolerances(s->mem, sp->rtol, s->abstol) < 0 ||
        ERKStepRootInit(s->mem, s->c.nroots, roots_cb) < 0 ||
        ERKStepSetMaxNumSteps(s->mem, 2000000) < 0 || ERKStepSetNoInactiveRootWarn(s->mem) < 0)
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
  st = build_solver(s, err);
  if (st) {
    pneu_sim_destroy(s);
    return st;
  }
  *out = s;
  return PNEU_OK;
}

pneu_status pneu_sim_set_params(pneu_sim *s, const pneu_params *p, pneu_error *err) {
  pneu_status st = pneu_params_validate(p, err);
  if (st) return st;
  pneu_circuit_init(&s->c, p);
  if ((int)p->control.level == s->level && (int)p->brake.type == s->brake_type &&
      p->sim.solver == s->solver) {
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

static pneu_status solver_failure(pneu_sim *s, double t, int flag, pneu_error *err) {
  char *name = s->solver == PNEU_SOLVER_BDF ? CVodeGetReturnFlagName(flag)
                                            : ERKStepGetReturnFlagName(flag);
  char state[640];
  size_t used = 0;
  const double *y = N_VGetArrayPointer(s->y);
  for (int i = 0; i < s->c.L.n && used < sizeof state; ++i)
    used += (size_t)snprintf(state + used, sizeof state - used, "%s%s = %.6g %s", i ? ", " : "",
                             s->c.state_name[i], y[i], s->c.state_unit[i]);
  pneu_error_set(err, PNEU_ESOLVER,
                 "%s failed at t = %.9g s: %s%s%s%s; phase %s, carriage mode %d; state: %s",
                 s->solver == PNEU_SOLVER_BDF ? "CVODE" : "ARKODE", t, name ? name : "?",
                 s->sundials_msg[0] ? " (" : "", s->sundials_msg, s->sundials_msg[0] ? ")" : "",
                 phase_name(s->c.m.plc.phase), s->c.m.carriage, state);
  free(name);
  if (s->rhs_bad && strlen(err->message) + 40 < sizeof err->message)
    strcat(err->message, "; the derivatives were not finite");
  return PNEU_ESOLVER;
}

static pneu_status record(pneu_sim *s, pneu_trace *tr, double t, pneu_error *err) {
  if (!tr) return PNEU_OK;
  double row[PNEU_COL_COUNT];
  pneu_circuit_output(&s->c, t, N_VGetArrayPointer(s->y), row);
  if (pneu_trace_push(tr, row)) return pneu_error_set(err, PNEU_ENOMEM, "out of memory (trace)");
  return PNEU_OK;
}

static pneu_status record_events(pneu_sim *s, pneu_trace *tr, pneu_result *res,
                                 const pneu_event *ev, int n, pneu_error *err) {
  for (int i = 0; i < n; ++i) {
    if (ev[i].kind == PNEU_EVENT_COMMAND) {
      int k = ev[i].what[0] == 'B' ? 1 : ev[i].what[0] == 'C' ? 2 : ev[i].what[0] == 'D' ? 3 : 0;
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
  int rootsfound[PNEU_MAX_ROOTS];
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
  if (reinit(s, 0.0) < 0) return solver_failure(s, 0.0, -1, err);
  memset(&s->acc, 0, sizeof s->acc);
  if ((st = record(s, tr, 0.0, err))) return st;

  double t = 0.0, t_final = sp->t_end, t_last_event = -1.0;
  long k_out = 1, events = 0, events_here = 0;
  res->v_max = 0.0;
  while (t < t_final) {
    double tout = tr ? fmin((double)k_out * sp->dt_out, t_final) : t_final;
    if (tout <= t) { ++k_out; continue; }
    int flag;
    if (s->solver == PNEU_SOLVER_BDF)
      flag = CVode(s->mem, tout, s->y, &t, CV_NORMAL);
    else
      flag = ERKStepEvolve(s->mem, tout, s->y, &t, ARK_NORMAL);
    if (flag < 0) {
      collect_stats(s);
      res->stats = s->acc;
      res->t_end = t;
      return solver_failure(s, t, flag, err);
    }
    res->v_max = fmax(res->v_max, fabs(y[c->L.v]));
    if (flag == CV_ROOT_RETURN) { /* CV_ROOT_RETURN == ARK_ROOT_RETURN == 2 */
      if (s->solver == PNEU_SOLVER_BDF)
        CVodeGetRootInfo(s->mem, rootsfound);
      else
        ERKStepGetRootInfo(s->mem, rootsfound);
      int n = pneu_circuit_handle(c, t, y, rootsfound, ev);
      if ((st = record_events(s, tr, res, ev, n, err))) return st;
      events_here = (t - t_last_event <= 1e-12 * fmax(1.0, t)) ? events_here + 1 : 0;
      t_last_event = t;
      if (++events > MAX_EVENTS_PER_RUN || events_here > MAX_EVENTS_AT_ONE_TIME) {
        collect_stats(s);
        res->stats = s->acc;
        return pneu_error_set(err, PNEU_ESOLVER,
                              "event chattering at t = %.9g s: %ld events (phase %s)", t, events,
                              phase_name(c->m.plc.phase));
      }
      if (c->m.stopped && isnan(res->t_stop)) {
        res->t_stop = t;
        t_final = fmin(sp->t_end, t + sp->t_hold);
      }
      if (reinit(s, t) < 0) return solver_failure(s, t, -1, err);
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
