/*
 * The drive's FMI 3.0 FMU through a small importer (tests/fmu/importer.h): `pneudrive fmu
 * examples/paper.json` exported, unzipped (libzip), modelDescription.xml read and checked
 * (libxml2), the binary loaded with dlopen, and the reference cycle run
 *   - Model Exchange with the importer's own event loop: Heun's method at a fixed 10 µs step,
 *     the crossings of the event indicators located by bisection inside the step;
 *   - Model Exchange with CVODE (root finding on the FMU's indicators);
 *   - Co-Simulation with 1 ms communication steps;
 * each against pneu_sim_run of the same file: the command times B, D and the stop within the
 * importer's step, and (Co-Simulation) x within 1e-4 m and the chamber pressures within 1 %
 * at every communication point. Then two instances at once, and misuse: unknown value
 * references, a set of a constant, calls in the wrong state, NULL arguments -> fmi3Error with
 * a logged message.
 */
#include "importer.h"

#include <dlfcn.h>

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include "fmu/fmi3FunctionTypes.h"

typedef struct api {
  void *so;
#define F_(name) fmi3##name##TYPE *name;
  F_(GetVersion) F_(InstantiateModelExchange) F_(InstantiateCoSimulation) F_(FreeInstance)
  F_(EnterInitializationMode) F_(ExitInitializationMode) F_(EnterEventMode) F_(Terminate)
  F_(Reset) F_(GetFloat64) F_(SetFloat64) F_(GetInt32) F_(SetInt32) F_(GetBoolean)
  F_(SetBoolean) F_(UpdateDiscreteStates) F_(EnterContinuousTimeMode)
  F_(CompletedIntegratorStep) F_(SetTime) F_(SetContinuousStates)
  F_(GetContinuousStateDerivatives) F_(GetEventIndicators) F_(GetContinuousStates)
  F_(GetNominalsOfContinuousStates) F_(GetNumberOfEventIndicators)
  F_(GetNumberOfContinuousStates) F_(DoStep) F_(GetString) F_(EnterStepMode)
  F_(InstantiateScheduledExecution) F_(SetDebugLogging)
#undef F_
} api;

typedef struct logbook {
  int errors, messages;
  char last[1024];
} logbook;

static void logger(fmi3InstanceEnvironment env, fmi3Status status, fmi3String category,
                   fmi3String message) {
  logbook *lb = env;
  (void)category;
  lb->messages++;
  if (status >= fmi3Error) lb->errors++;
  snprintf(lb->last, sizeof lb->last, "%s", message);
}

static imp_fmu fmu;
static api A;
static pneu_params ref_params;
static pneu_trace ref_tr;
static pneu_result ref;

static int setup(void **state) {
  (void)state;
  imp_open(&fmu, "paper.json", "");
  assert_int_equal(fmu.fmi, 3);
  A.so = dlopen(fmu.so, RTLD_NOW | RTLD_LOCAL);
  if (!A.so) {
    print_error("dlopen %s: %s\n", fmu.so, dlerror());
    return -1;
  }
#define F_(name)                                                                  \
  *(void **)(&A.name) = dlsym(A.so, "fmi3" #name);                                \
  if (!A.name) {                                                                  \
    print_error("fmi3" #name " is not exported\n");                              \
    return -1;                                                                    \
  }
  F_(GetVersion) F_(InstantiateModelExchange) F_(InstantiateCoSimulation) F_(FreeInstance)
  F_(EnterInitializationMode) F_(ExitInitializationMode) F_(EnterEventMode) F_(Terminate)
  F_(Reset) F_(GetFloat64) F_(SetFloat64) F_(GetInt32) F_(SetInt32) F_(GetBoolean)
  F_(SetBoolean) F_(UpdateDiscreteStates) F_(EnterContinuousTimeMode)
  F_(CompletedIntegratorStep) F_(SetTime) F_(SetContinuousStates)
  F_(GetContinuousStateDerivatives) F_(GetEventIndicators) F_(GetContinuousStates)
  F_(GetNominalsOfContinuousStates) F_(GetNumberOfEventIndicators)
  F_(GetNumberOfContinuousStates) F_(DoStep) F_(GetString) F_(EnterStepMode)
  F_(InstantiateScheduledExecution) F_(SetDebugLogging)
#undef F_
  load_example(&ref_params, "paper.json");
  run_cycle(&ref_params, &ref_tr, &ref);
  return 0;
}

static int teardown(void **state) {
  (void)state;
  if (A.so) dlclose(A.so);
  pneu_trace_free(&ref_tr);
  imp_cleanup(&fmu);
  return 0;
}

/* ---- helpers ------------------------------------------------------------------------------ */

#define OK(call) assert_int_equal((call), fmi3OK)

typedef struct me {
  fmi3Instance inst;
  size_t n, ng;
  double t;
  double x[64], g[64];
  double t_stage[6]; /* first time of each stage value (NaN: never) */
  unsigned vr_stage;
  logbook lb;
} me;

static void record_stage(me *s) {
  fmi3Int32 stage = 0;
  OK(A.GetInt32(s->inst, &s->vr_stage, 1, &stage, 1));
  if (stage >= 1 && stage <= 5 && isnan(s->t_stage[stage])) s->t_stage[stage] = s->t;
}

/* Event Mode until the discrete states settle; the states again if they changed. */
static int event_iteration(me *s) {
  fmi3Boolean need = fmi3True, term, nom, vals, defined;
  fmi3Float64 next;
  int changed = 0, k = 0;
  while (need) {
    OK(A.UpdateDiscreteStates(s->inst, &need, &term, &nom, &vals, &defined, &next));
    changed |= vals;
    assert_true(++k < 100);
    assert_false(term);
  }
  if (changed) OK(A.GetContinuousStates(s->inst, s->x, s->n));
  record_stage(s);
  return changed;
}

static void me_start(me *s) {
  memset(s, 0, sizeof *s);
  for (int i = 0; i < 6; ++i) s->t_stage[i] = NAN;
  s->vr_stage = imp_vr(&fmu, "stage");
  s->inst = A.InstantiateModelExchange("me", fmu.token, fmu.resources, fmi3False, fmi3False,
                                      &s->lb, logger);
  assert_non_null(s->inst);
  OK(A.GetNumberOfContinuousStates(s->inst, &s->n));
  OK(A.GetNumberOfEventIndicators(s->inst, &s->ng));
  assert_int_equal((int)s->n, fmu.nstates);
  assert_int_equal((int)s->ng, fmu.nindicators);
  OK(A.EnterInitializationMode(s->inst, fmi3False, 0.0, 0.0, fmi3False, 0.0));
  OK(A.ExitInitializationMode(s->inst));
  OK(A.GetContinuousStates(s->inst, s->x, s->n));
  event_iteration(s);
  OK(A.EnterContinuousTimeMode(s->inst));
  OK(A.GetEventIndicators(s->inst, s->g, s->ng));
}

static void derivs(me *s, double t, const double *x, double *dx) {
  OK(A.SetTime(s->inst, t));
  OK(A.SetContinuousStates(s->inst, x, s->n));
  OK(A.GetContinuousStateDerivatives(s->inst, dx, s->n));
}

/* One Heun step of size h from (s->t, s->x) into x1 and the indicators there into g1. */
static void heun(me *s, double h, double *x1, double *g1) {
  double k1[64], k2[64], xp[64];
  derivs(s, s->t, s->x, k1);
  for (size_t i = 0; i < s->n; ++i) xp[i] = s->x[i] + h * k1[i];
  derivs(s, s->t + h, xp, k2);
  for (size_t i = 0; i < s->n; ++i) x1[i] = s->x[i] + 0.5 * h * (k1[i] + k2[i]);
  OK(A.SetTime(s->inst, s->t + h));
  OK(A.SetContinuousStates(s->inst, x1, s->n));
  OK(A.GetEventIndicators(s->inst, g1, s->ng));
}

static int crossed(const double *g0, const double *g1, size_t n) {
  for (size_t i = 0; i < n; ++i)
    if ((g0[i] < 0 && g1[i] >= 0) || (g0[i] > 0 && g1[i] <= 0)) return 1;
  return 0;
}

/* Compare the stage times with the reference within tol. */
static void check_times(const me *s, double tol, const char *how) {
  /* stage 2 = B (t_cmd[1]), 4 = D (t_cmd[3]), 5 = at rest braked (t_cmd[4]) */
  const int stage[] = {2, 4, 5};
  const int cmd[] = {1, 3, 4};
  for (int k = 0; k < 3; ++k) {
    assert_false(isnan(ref.t_cmd[cmd[k]]));
    print_message("%s: stage %d at %.7f s, pneu_sim_run %.7f s (|diff| %.2g s, tol %.2g s)\n",
                  how, stage[k], s->t_stage[stage[k]], ref.t_cmd[cmd[k]],
                  fabs(s->t_stage[stage[k]] - ref.t_cmd[cmd[k]]), tol);
    assert_close(s->t_stage[stage[k]], ref.t_cmd[cmd[k]], tol);
  }
}

/* ---- Model Exchange, fixed step ----------------------------------------------------------- */

static void test_me_fixed_step(void **state) {
  (void)state;
  const double h = 1e-5;
  me s;
  me_start(&s);
  double x1[64], g1[64];
  long events = 0, resets = 0;
  while (s.t < ref.t_end - 1e-12) {
    const double step = fmin(h, ref.t_end - s.t);
    heun(&s, step, x1, g1);
    if (crossed(s.g, g1, s.ng)) { /* locate the first crossing inside the step */
      double lo = 0.0, hi = step;
      while (hi - lo > 1e-12) {
        const double mid = 0.5 * (lo + hi);
        heun(&s, mid, x1, g1);
        if (crossed(s.g, g1, s.ng)) hi = mid;
        else lo = mid;
      }
      heun(&s, hi, x1, g1);
      s.t += hi;
      memcpy(s.x, x1, s.n * sizeof *x1);
      OK(A.EnterEventMode(s.inst));
      resets += event_iteration(&s);
      ++events;
      OK(A.EnterContinuousTimeMode(s.inst));
      OK(A.SetContinuousStates(s.inst, s.x, s.n));
      OK(A.GetEventIndicators(s.inst, s.g, s.ng));
      continue;
    }
    s.t += step;
    memcpy(s.x, x1, s.n * sizeof *x1);
    memcpy(s.g, g1, s.ng * sizeof *g1);
    fmi3Boolean enter, term;
    OK(A.CompletedIntegratorStep(s.inst, fmi3True, &enter, &term));
    record_stage(&s);
  }
  print_message("ME fixed step h = %g s: %ld events (%ld reset a state), x_end = %.7f m, "
                "pneu_sim_run %.7f m\n", h, events, resets, s.x[0], ref.x_stop);
  assert_true(events >= 3 && resets >= 1); /* B, D, the stick at rest at least */
  check_times(&s, h, "ME fixed step");
  assert_close(s.x[0], ref.x_stop, 1e-4);
  OK(A.Terminate(s.inst));
  A.FreeInstance(s.inst);
  assert_int_equal(s.lb.errors, 0);
}

/* ---- Model Exchange, CVODE ---------------------------------------------------------------- */

static int cv_rhs(sunrealtype t, N_Vector y, N_Vector yd, void *ud) {
  me *s = ud;
  if (A.SetTime(s->inst, t) || A.SetContinuousStates(s->inst, N_VGetArrayPointer(y), s->n) ||
      A.GetContinuousStateDerivatives(s->inst, N_VGetArrayPointer(yd), s->n))
    return -1;
  return 0;
}

static int cv_roots(sunrealtype t, N_Vector y, sunrealtype *g, void *ud) {
  me *s = ud;
  if (A.SetTime(s->inst, t) || A.SetContinuousStates(s->inst, N_VGetArrayPointer(y), s->n) ||
      A.GetEventIndicators(s->inst, g, s->ng))
    return -1;
  return 0;
}

static void test_me_cvode(void **state) {
  (void)state;
  me s;
  me_start(&s);
  SUNContext ctx;
  assert_true(SUNContext_Create(NULL, &ctx) >= 0);
  N_Vector y = N_VNew_Serial((sunindextype)s.n, ctx), atol = N_VClone(y);
  memcpy(N_VGetArrayPointer(y), s.x, s.n * sizeof(double));
  OK(A.GetNominalsOfContinuousStates(s.inst, N_VGetArrayPointer(atol), s.n));
  N_VScale(1e-8, atol, atol);
  void *cv = CVodeCreate(CV_BDF, ctx);
  SUNMatrix J = SUNDenseMatrix((sunindextype)s.n, (sunindextype)s.n, ctx);
  SUNLinearSolver LS = SUNLinSol_Dense(y, J, ctx);
  assert_true(CVodeInit(cv, cv_rhs, 0.0, y) >= 0 && CVodeSetUserData(cv, &s) >= 0 &&
              CVodeSVtolerances(cv, 1e-8, atol) >= 0 && CVodeSetLinearSolver(cv, LS, J) >= 0 &&
              CVodeRootInit(cv, (int)s.ng, cv_roots) >= 0 &&
              CVodeSetMaxNumSteps(cv, 100000) >= 0 && CVodeSetNoInactiveRootWarn(cv) >= 0);
  const double dt_out = 1e-3;
  long events = 0;
  double tout = dt_out;
  while (s.t < ref.t_end - 1e-12) {
    double t;
    const int flag = CVode(cv, fmin(tout, ref.t_end), y, &t, CV_NORMAL);
    assert_true(flag >= 0);
    s.t = t;
    memcpy(s.x, N_VGetArrayPointer(y), s.n * sizeof(double));
    OK(A.SetTime(s.inst, t));
    OK(A.SetContinuousStates(s.inst, s.x, s.n));
    if (flag == CV_ROOT_RETURN) {
      OK(A.EnterEventMode(s.inst));
      event_iteration(&s);
      ++events;
      OK(A.EnterContinuousTimeMode(s.inst));
      memcpy(N_VGetArrayPointer(y), s.x, s.n * sizeof(double));
      assert_true(CVodeReInit(cv, t, y) >= 0);
    } else {
      fmi3Boolean enter, term;
      OK(A.CompletedIntegratorStep(s.inst, fmi3True, &enter, &term));
      record_stage(&s);
      tout += dt_out;
    }
  }
  print_message("ME with CVODE: %ld events, x_end = %.7f m, pneu_sim_run %.7f m\n", events,
                s.x[0], ref.x_stop);
  /* CVODE locates the roots; the difference is the two runs' tolerances */
  check_times(&s, 1e-5, "ME CVODE");
  assert_close(s.x[0], ref.x_stop, 1e-5);
  CVodeFree(&cv);
  SUNLinSolFree(LS);
  SUNMatDestroy(J);
  N_VDestroy(y);
  N_VDestroy(atol);
  SUNContext_Free(&ctx);
  OK(A.Terminate(s.inst));
  A.FreeInstance(s.inst);
  assert_int_equal(s.lb.errors, 0);
}

/* ---- Co-Simulation ------------------------------------------------------------------------ */

typedef struct cs_run {
  double t_stage[6];
  double x_end, dx_max, dp_max; /* largest |x - x_ref| [m] and |p - p_ref|/p_ref */
  int steps;
} cs_run;

static fmi3Instance cs_new(logbook *lb, const char *name) {
  fmi3Instance c = A.InstantiateCoSimulation(name, fmu.token, fmu.resources, fmi3False, fmi3False,
                                             fmi3False, fmi3False, NULL, 0, lb, logger, NULL);
  assert_non_null(c);
  return c;
}

static void cs_init(fmi3Instance c) {
  OK(A.EnterInitializationMode(c, fmi3False, 0.0, 0.0, fmi3True, ref.t_end));
  OK(A.ExitInitializationMode(c));
}

/* One communication step and the comparison with the reference trace at its end. */
static void cs_step(fmi3Instance c, double t, double h, cs_run *r, int compare) {
  fmi3Boolean ev, term, early;
  fmi3Float64 last;
  OK(A.DoStep(c, t, h, fmi3True, &ev, &term, &early, &last));
  assert_close(last, t + h, 1e-12);
  const unsigned vr[] = {imp_vr(&fmu, "x_m"), imp_vr(&fmu, "p1_Pa"), imp_vr(&fmu, "p2_Pa")};
  double v[3];
  fmi3Int32 stage;
  const unsigned vs = imp_vr(&fmu, "stage");
  OK(A.GetFloat64(c, vr, 3, v, 3));
  OK(A.GetInt32(c, &vs, 1, &stage, 1));
  if (stage >= 1 && stage <= 5 && isnan(r->t_stage[stage])) r->t_stage[stage] = t + h;
  r->x_end = v[0];
  r->steps++;
  if (!compare) return;
  const double tt = t + h;
  r->dx_max = fmax(r->dx_max, fabs(v[0] - pneu_trace_value_at(&ref_tr, PNEU_COL_X, tt)));
  const double p1 = pneu_trace_value_at(&ref_tr, PNEU_COL_P1, tt);
  const double p2 = pneu_trace_value_at(&ref_tr, PNEU_COL_P2, tt);
  r->dp_max = fmax(r->dp_max, fmax(fabs(v[1] - p1) / p1, fabs(v[2] - p2) / p2));
}

static void cs_reset(cs_run *r) {
  memset(r, 0, sizeof *r);
  for (int i = 0; i < 6; ++i) r->t_stage[i] = NAN;
}

static void test_cs(void **state) {
  (void)state;
  logbook lb = {0};
  fmi3Instance c = cs_new(&lb, "cs");
  cs_init(c);
  const double h = 1e-3;
  cs_run r;
  cs_reset(&r);
  const int n = (int)floor(ref.t_end / h + 1e-9);
  for (int k = 0; k < n; ++k) cs_step(c, k * h, h, &r, 1);
  print_message("CS 1 ms: %d steps, max |x - x_ref| = %.3g m, max |p - p_ref|/p_ref = %.3g, "
                "x_end = %.7f m, pneu_sim_run %.7f m\n",
                r.steps, r.dx_max, r.dp_max, r.x_end, ref.x_stop);
  assert_true(r.dx_max <= 1e-4);
  assert_true(r.dp_max <= 0.01);
  me times = {0};
  memcpy(times.t_stage, r.t_stage, sizeof r.t_stage);
  check_times(&times, h, "CS 1 ms (end of the step seeing it)");
  OK(A.Terminate(c));
  A.FreeInstance(c);
  assert_int_equal(lb.errors, 0);
}

/* Two instances at once, one with a later slow-down point: the other's run is the one it gives
 * alone (no shared state), the moved one slows down later. */
static void test_two_instances(void **state) {
  (void)state;
  logbook la = {0}, lb = {0}, lc = {0};
  const double h = 1e-3;
  const int n = 500;
  cs_run alone, ra, rb;
  cs_reset(&alone);
  cs_reset(&ra);
  cs_reset(&rb);
  fmi3Instance c = cs_new(&lc, "alone");
  cs_init(c);
  for (int k = 0; k < n; ++k) cs_step(c, k * h, h, &alone, 0);
  A.FreeInstance(c);
  fmi3Instance a = cs_new(&la, "a"), b = cs_new(&lb, "b");
  const unsigned vr_slow = imp_vr(&fmu, "control.x_slow");
  const double later = ref_params.control.x_slow + 0.01;
  OK(A.SetFloat64(b, &vr_slow, 1, &later, 1));
  cs_init(a);
  cs_init(b);
  for (int k = 0; k < n; ++k) {
    cs_step(a, k * h, h, &ra, 0);
    cs_step(b, k * h, h, &rb, 0);
  }
  assert_close(ra.x_end, alone.x_end, 1e-12);
  assert_close(ra.t_stage[2], alone.t_stage[2], 1e-12);
  assert_lt(ra.t_stage[2] + 5 * h, rb.t_stage[2]); /* 10 mm later at about 1 m/s */
  A.FreeInstance(a);
  A.FreeInstance(b);
  assert_int_equal(la.errors + lb.errors + lc.errors, 0);
}

/* ---- misuse ------------------------------------------------------------------------------- */

#define MISUSE(lb, call, what)                                                               \
  do {                                                                                       \
    const int before_ = (lb).errors;                                                         \
    const fmi3Status st_ = (call);                                                           \
    if (st_ != fmi3Error || (lb).errors != before_ + 1) {                                    \
      print_error("%s: status %d, %d error message(s) logged, expected fmi3Error and one\n", \
                  what, (int)st_, (lb).errors - before_);                                    \
      fail();                                                                                \
    }                                                                                        \
  } while (0)

static void test_misuse(void **state) {
  (void)state;
  logbook lb = {0};
  /* a wrong token, no resources: no instance, a message */
  assert_null(A.InstantiateModelExchange("bad", "{not-this-one}", fmu.resources, fmi3False,
                                         fmi3True, &lb, logger));
  assert_int_equal(lb.errors, 1);
  assert_non_null(strstr(lb.last, "instantiation token"));
  assert_null(A.InstantiateCoSimulation("bad", fmu.token, NULL, fmi3False, fmi3True, fmi3False,
                                        fmi3False, NULL, 0, &lb, logger, NULL));
  assert_int_equal(lb.errors, 2);
  assert_null(A.InstantiateScheduledExecution("bad", fmu.token, fmu.resources, fmi3False,
                                              fmi3True, &lb, logger, NULL, NULL, NULL));
  assert_int_equal(lb.errors, 3);
  A.FreeInstance(NULL);
  assert_int_equal(A.Terminate(NULL), fmi3Error);
  assert_int_equal(A.DoStep(NULL, 0, 1e-3, fmi3True, NULL, NULL, NULL, NULL), fmi3Error);
  lb.errors = 0;

  fmi3Instance m = A.InstantiateModelExchange("me", fmu.token, fmu.resources, fmi3False,
                                              fmi3True, &lb, logger);
  assert_non_null(m);
  double v = 0.0, x[64], g[64];
  const unsigned bad = 99999, level = imp_vr(&fmu, "control.level"),
                 xm = imp_vr(&fmu, "x_m"), bore = imp_vr(&fmu, "cylinder.bore"),
                 slow = imp_vr(&fmu, "control.x_slow"), fext = imp_vr(&fmu, "F_ext"),
                 brake = imp_vr(&fmu, "cmd_brake");
  size_t n = 0;
  OK(A.GetNumberOfContinuousStates(m, &n));
  /* wrong state: before initialization */
  MISUSE(lb, A.GetContinuousStates(m, x, n), "GetContinuousStates in Instantiated");
  MISUSE(lb, A.GetFloat64(m, &xm, 1, &v, 1), "GetFloat64 in Instantiated");
  MISUSE(lb, A.EnterEventMode(m), "EnterEventMode in Instantiated");
  MISUSE(lb, A.ExitInitializationMode(m), "ExitInitializationMode in Instantiated");
  /* unknown value reference, a constant, an output, a wrong type, out of range */
  MISUSE(lb, A.SetFloat64(m, &bad, 1, &v, 1), "SetFloat64 unknown value reference");
  assert_non_null(strstr(lb.last, "99999"));
  const fmi3Int32 one = 1;
  MISUSE(lb, A.SetInt32(m, &level, 1, &one, 1), "SetInt32 of the constant control.level");
  assert_non_null(strstr(lb.last, "constant"));
  MISUSE(lb, A.SetFloat64(m, &xm, 1, &v, 1), "SetFloat64 of an output");
  MISUSE(lb, A.SetFloat64(m, &level, 1, &v, 1), "SetFloat64 of an Int32 variable");
  const double zero = 0.0;
  MISUSE(lb, A.SetFloat64(m, &bore, 1, &zero, 1), "SetFloat64 cylinder.bore = 0");
  assert_non_null(strstr(lb.last, "range"));
  /* NULL arguments and wrong sizes */
  MISUSE(lb, A.SetFloat64(m, NULL, 1, &v, 1), "SetFloat64 NULL value references");
  MISUSE(lb, A.SetFloat64(m, &slow, 1, NULL, 1), "SetFloat64 NULL values");
  MISUSE(lb, A.SetFloat64(m, &slow, 1, &v, 2), "SetFloat64 nValues != nValueReferences");
  MISUSE(lb, A.GetNumberOfContinuousStates(m, NULL), "GetNumberOfContinuousStates NULL");
  /* a string variable does not exist */
  fmi3String sv;
  MISUSE(lb, A.GetString(m, &xm, 1, &sv, 1), "GetString of a Float64");

  OK(A.EnterInitializationMode(m, fmi3False, 0, 0, fmi3False, 0));
  MISUSE(lb, A.EnterInitializationMode(m, fmi3False, 0, 0, fmi3False, 0), "EnterInitializationMode twice");
  OK(A.GetFloat64(m, &xm, 1, &v, 1));
  assert_close(v, ref_params.carriage.x_init, 1e-3); /* the initial position */
  MISUSE(lb, A.GetFloat64(m, &xm, 1, NULL, 1), "GetFloat64 NULL values");
  OK(A.ExitInitializationMode(m));
  /* Event Mode: a fixed parameter cannot change, a tunable one and a discrete input can */
  MISUSE(lb, A.SetFloat64(m, &bore, 1, &v, 1), "SetFloat64 of a fixed parameter in Event Mode");
  const double x_slow = ref_params.control.x_slow;
  OK(A.SetFloat64(m, &slow, 1, &x_slow, 1));
  fmi3Boolean need, term, nom, vals, def;
  fmi3Float64 next;
  MISUSE(lb, A.UpdateDiscreteStates(m, NULL, &term, &nom, &vals, &def, &next), "UpdateDiscreteStates NULL");
  OK(A.UpdateDiscreteStates(m, &need, &term, &nom, &vals, &def, &next));
  MISUSE(lb, A.DoStep(m, 0, 1e-3, fmi3True, &need, &term, &nom, &next), "DoStep on a Model Exchange instance");
  MISUSE(lb, A.CompletedIntegratorStep(m, fmi3True, &need, &term), "CompletedIntegratorStep in Event Mode");
  OK(A.EnterContinuousTimeMode(m));
  /* Continuous-Time Mode: only continuous inputs */
  const fmi3Boolean on = fmi3True;
  MISUSE(lb, A.SetBoolean(m, &brake, 1, &on, 1), "SetBoolean of a discrete input in Continuous-Time Mode");
  const double F = 25.0;
  OK(A.SetFloat64(m, &fext, 1, &F, 1));
  MISUSE(lb, A.SetContinuousStates(m, x, n + 1), "SetContinuousStates with a wrong size");
  MISUSE(lb, A.SetContinuousStates(m, NULL, n), "SetContinuousStates NULL");
  MISUSE(lb, A.GetEventIndicators(m, g, 1), "GetEventIndicators with a wrong size");
  MISUSE(lb, A.GetContinuousStateDerivatives(m, NULL, n), "GetContinuousStateDerivatives NULL");
  OK(A.Terminate(m));
  MISUSE(lb, A.SetTime(m, 1.0), "SetTime after Terminate");
  MISUSE(lb, A.Terminate(m), "Terminate twice");
  OK(A.GetFloat64(m, &xm, 1, &v, 1)); /* values can be read after Terminate */
  OK(A.Reset(m));                    /* and the instance used again */
  OK(A.EnterInitializationMode(m, fmi3False, 0, 0, fmi3False, 0));
  OK(A.ExitInitializationMode(m));
  A.FreeInstance(m); /* in Event Mode */

  fmi3Instance c = cs_new(&lb, "cs");
  MISUSE(lb, A.DoStep(c, 0, 1e-3, fmi3True, &need, &term, &nom, &next), "DoStep before initialization");
  cs_init(c);
  MISUSE(lb, A.DoStep(c, 0.5, 1e-3, fmi3True, &need, &term, &nom, &next), "DoStep at the wrong time");
  MISUSE(lb, A.DoStep(c, 0, -1e-3, fmi3True, &need, &term, &nom, &next), "DoStep with a negative step");
  MISUSE(lb, A.DoStep(c, 0, 1e-3, fmi3True, NULL, &term, &nom, &next), "DoStep NULL");
  MISUSE(lb, A.EnterEventMode(c), "EnterEventMode on Co-Simulation");
  MISUSE(lb, A.EnterStepMode(c), "EnterStepMode without event mode");
  MISUSE(lb, A.GetContinuousStates(c, x, n), "GetContinuousStates in Step Mode");
  A.FreeInstance(c); /* in Step Mode */
  assert_string_equal(A.GetVersion(), "3.0");
}

/* External commands: with external_commands the PLC issues nothing; braking commanded by the
 * inputs at 0.2 s (supply and drain closed, brake on) stops the carriage short of where the
 * PLC stops it, and the stage follows the commands. */
static void test_external_commands(void **state) {
  (void)state;
  logbook lb = {0};
  fmi3Instance c = cs_new(&lb, "external");
  const unsigned ext = imp_vr(&fmu, "external_commands"), sup = imp_vr(&fmu, "cmd_supply"),
                 drn = imp_vr(&fmu, "cmd_drain"), dfs = imp_vr(&fmu, "cmd_drain_fast"),
                 brk = imp_vr(&fmu, "cmd_brake"), stopped = imp_vr(&fmu, "stopped");
  const fmi3Boolean on = fmi3True;
  OK(A.SetBoolean(c, &ext, 1, &on, 1));
  cs_init(c);
  const double h = 1e-3;
  cs_run r;
  cs_reset(&r);
  int k = 0;
  for (; k < 200; ++k) cs_step(c, k * h, h, &r, 0);
  assert_true(isnan(r.t_stage[2])); /* no B: the PLC is out */
  const double x_cmd = r.x_end;
  const unsigned vrs[] = {sup, drn, dfs, brk};
  const fmi3Boolean vals[] = {fmi3False, fmi3False, fmi3False, fmi3True};
  OK(A.SetBoolean(c, vrs, 4, vals, 4));
  fmi3Boolean at_rest = fmi3False;
  for (; k < 600 && !at_rest; ++k) {
    cs_step(c, k * h, h, &r, 0);
    OK(A.GetBoolean(c, &stopped, 1, &at_rest, 1));
  }
  print_message("external commands: brake at 0.2 s (x = %.4f m), at rest at %.3f s, x = %.4f m "
                "(the PLC's cycle: %.4f m)\n", x_cmd, k * h, r.x_end, ref.x_stop);
  assert_true(at_rest);
  assert_close(r.t_stage[4], 0.201, 1e-9); /* the step after the commands sees D */
  assert_lt(x_cmd, r.x_end);
  assert_lt(r.x_end, ref.x_stop - 0.05);
  A.FreeInstance(c);
  assert_int_equal(lb.errors, 0);
}

/* Another drive in Co-Simulation at 1 ms against its pneu_sim_run, same tolerances. */
static void cs_config(const char *config) {
  imp_fmu *cf = calloc(1, sizeof *cf);
  assert_non_null(cf);
  imp_open(cf, config, "--interface cs");
  assert_false(cf->has_me);
  void *so = dlopen(cf->so, RTLD_NOW | RTLD_LOCAL);
  assert_non_null(so);
  fmi3InstantiateCoSimulationTYPE *inst;
  fmi3DoStepTYPE *step;
  fmi3GetFloat64TYPE *get;
  fmi3EnterInitializationModeTYPE *enter;
  fmi3ExitInitializationModeTYPE *leave;
  fmi3FreeInstanceTYPE *release;
  *(void **)(&inst) = dlsym(so, "fmi3InstantiateCoSimulation");
  *(void **)(&step) = dlsym(so, "fmi3DoStep");
  *(void **)(&get) = dlsym(so, "fmi3GetFloat64");
  *(void **)(&enter) = dlsym(so, "fmi3EnterInitializationMode");
  *(void **)(&leave) = dlsym(so, "fmi3ExitInitializationMode");
  *(void **)(&release) = dlsym(so, "fmi3FreeInstance");
  assert_true(inst && step && get && enter && leave && release);
  pneu_params p;
  pneu_trace tr;
  pneu_result rr;
  load_example(&p, config);
  run_cycle(&p, &tr, &rr);
  logbook lb = {0};
  fmi3Instance c = inst("circuit", cf->token, cf->resources, fmi3False, fmi3False, fmi3False,
                        fmi3False, NULL, 0, &lb, logger, NULL);
  assert_non_null(c);
  OK(enter(c, fmi3False, 0, 0, fmi3False, 0));
  OK(leave(c));
  const unsigned vr[] = {imp_vr(cf, "x_m"), imp_vr(cf, "p1_Pa"), imp_vr(cf, "p2_Pa"),
                         imp_vr(cf, "dd_slow_Pa")};
  const double h = 1e-3;
  double dx = 0, dp = 0, ddd = 0, v[4];
  const int n = (int)floor(rr.t_end / h + 1e-9);
  for (int k = 0; k < n; ++k) {
    fmi3Boolean ev, term, early;
    fmi3Float64 last;
    OK(step(c, k * h, h, fmi3True, &ev, &term, &early, &last));
    OK(get(c, vr, 4, v, 4));
    const double t = (k + 1) * h;
    /* the sensor output ДД = P3 - P4 of the reference, within 1 % of the supply pressure */
    ddd = fmax(ddd, fabs(v[3] - (pneu_trace_value_at(&tr, PNEU_COL_P3, t) -
                                 pneu_trace_value_at(&tr, PNEU_COL_P4, t))));
    dx = fmax(dx, fabs(v[0] - pneu_trace_value_at(&tr, PNEU_COL_X, t)));
    const double p1 = pneu_trace_value_at(&tr, PNEU_COL_P1, t),
                 p2 = pneu_trace_value_at(&tr, PNEU_COL_P2, t);
    dp = fmax(dp, fmax(fabs(v[1] - p1) / p1, fabs(v[2] - p2) / p2));
  }
  print_message("%s, CS 1 ms: %d steps, max |x - x_ref| = %.3g m, max |p - p_ref|/p_ref = "
                "%.3g, x_end = %.6f m, pneu_sim_run %.6f m\n",
                config, n, dx, dp, v[0], rr.x_stop);
  assert_true(dx <= 1e-4);
  assert_true(dp <= 0.01);
  print_message("%s: max |ДД - (P3 - P4)_ref| = %.3g Pa\n", config, ddd);
  assert_true(ddd <= 0.01 * p.gas.p_supply);
  release(c);
  assert_int_equal(lb.errors, 0);
  dlclose(so);
  pneu_trace_free(&tr);
  imp_cleanup(cf);
  free(cf);
}

/* The circuit level (jet sensor, four spools, pilot). */
static void test_cs_circuit(void **state) {
  (void)state;
  cs_config("paper_circuit.json");
}

/* The proportional Р2 with the afe strategy (its spool a state, its ramps and dead band
 * events). */
static void test_cs_proportional(void **state) {
  (void)state;
  cs_config("afe.json");
}

/* A tunable parameter between steps: the slow-down point moved 20 mm further at 0.1 s (before
 * the carriage reaches it) delays B; a fixed one is refused in Step Mode. */
static void test_tunable_between_steps(void **state) {
  (void)state;
  logbook lb = {0};
  fmi3Instance c = cs_new(&lb, "tunable");
  cs_init(c);
  const double h = 1e-3;
  cs_run r;
  cs_reset(&r);
  const unsigned slow = imp_vr(&fmu, "control.x_slow"), bore = imp_vr(&fmu, "cylinder.bore");
  int k = 0;
  for (; k < 100; ++k) cs_step(c, k * h, h, &r, 0);
  const double later = ref_params.control.x_slow + 0.02, d = 0.05;
  OK(A.SetFloat64(c, &slow, 1, &later, 1));
  MISUSE(lb, A.SetFloat64(c, &bore, 1, &d, 1), "SetFloat64 of a fixed parameter in Step Mode");
  for (; k < 600; ++k) cs_step(c, k * h, h, &r, 0);
  print_message("x_slow + 20 mm at 0.1 s: B at %.3f s (the file's x_slow: %.4f s)\n",
                r.t_stage[2], ref.t_cmd[1]);
  assert_lt(ref.t_cmd[1] + 0.01, r.t_stage[2]); /* 20 mm at about 1 m/s: 20 ms later */
  A.FreeInstance(c);
  assert_int_equal(lb.errors, 1);
}

/* Model Exchange with external commands: cmd_brake (and the supply and drain closed) set in
 * Event Mode at 0.2 s: the update applies them (stage D) and the carriage stops short. */
static void test_me_external_in_event_mode(void **state) {
  (void)state;
  me s;
  memset(&s, 0, sizeof s);
  for (int i = 0; i < 6; ++i) s.t_stage[i] = NAN;
  s.vr_stage = imp_vr(&fmu, "stage");
  s.inst = A.InstantiateModelExchange("me-ext", fmu.token, fmu.resources, fmi3False, fmi3False,
                                      &s.lb, logger);
  assert_non_null(s.inst);
  OK(A.GetNumberOfContinuousStates(s.inst, &s.n));
  OK(A.GetNumberOfEventIndicators(s.inst, &s.ng));
  const unsigned ext = imp_vr(&fmu, "external_commands");
  const fmi3Boolean on = fmi3True;
  OK(A.SetBoolean(s.inst, &ext, 1, &on, 1));
  OK(A.EnterInitializationMode(s.inst, fmi3False, 0.0, 0.0, fmi3False, 0.0));
  OK(A.ExitInitializationMode(s.inst));
  OK(A.GetContinuousStates(s.inst, s.x, s.n));
  event_iteration(&s);
  OK(A.EnterContinuousTimeMode(s.inst));
  OK(A.GetEventIndicators(s.inst, s.g, s.ng));
  const double h = 1e-5;
  double x1[64], g1[64];
  int commanded = 0;
  const unsigned vrs[] = {imp_vr(&fmu, "cmd_supply"), imp_vr(&fmu, "cmd_drain"),
                          imp_vr(&fmu, "cmd_drain_fast"), imp_vr(&fmu, "cmd_brake")};
  const fmi3Boolean vals[] = {fmi3False, fmi3False, fmi3False, fmi3True};
  while (s.t < 0.4 - 1e-12) {
    if (!commanded && s.t >= 0.2 - 1e-12) { /* an external event */
      OK(A.EnterEventMode(s.inst));
      OK(A.SetBoolean(s.inst, vrs, 4, vals, 4));
      event_iteration(&s);
      OK(A.EnterContinuousTimeMode(s.inst));
      OK(A.GetEventIndicators(s.inst, s.g, s.ng));
      commanded = 1;
    }
    heun(&s, h, x1, g1);
    s.t += h;
    memcpy(s.x, x1, s.n * sizeof *x1);
    if (crossed(s.g, g1, s.ng)) { /* taken at the step here: only the rest matters */
      OK(A.EnterEventMode(s.inst));
      event_iteration(&s);
      OK(A.EnterContinuousTimeMode(s.inst));
      OK(A.SetContinuousStates(s.inst, s.x, s.n));
      OK(A.GetEventIndicators(s.inst, s.g, s.ng));
    } else {
      memcpy(s.g, g1, s.ng * sizeof *g1);
    }
  }
  print_message("ME external: D at %.5f s, at rest at %.5f s, x = %.4f m\n", s.t_stage[4],
                s.t_stage[5], s.x[0]);
  assert_true(isnan(s.t_stage[2]));          /* no B from the PLC */
  assert_close(s.t_stage[4], 0.2, 1e-9);     /* D when the inputs were set */
  assert_false(isnan(s.t_stage[5]));         /* and at rest after */
  assert_lt(s.x[0], ref.x_stop - 0.05);
  A.FreeInstance(s.inst);
  assert_int_equal(s.lb.errors, 0);
}

/* Terminate and FreeInstance in every state. */
static void test_free_everywhere(void **state) {
  (void)state;
  logbook lb = {0};
  for (int where = 0; where < 6; ++where) {
    fmi3Instance m = A.InstantiateModelExchange("free", fmu.token, fmu.resources, fmi3False,
                                                fmi3False, &lb, logger);
    assert_non_null(m);
    if (where >= 1) OK(A.EnterInitializationMode(m, fmi3False, 0, 0, fmi3False, 0));
    if (where == 2) OK(A.Terminate(m)); /* from Initialization Mode */
    if (where >= 3) OK(A.ExitInitializationMode(m));
    if (where >= 4) OK(A.EnterContinuousTimeMode(m));
    if (where == 5) OK(A.Terminate(m));
    if (where == 0) MISUSE(lb, A.Terminate(m), "Terminate in Instantiated");
    A.FreeInstance(m);
  }
  assert_int_equal(lb.errors, 1);
}

/* The FMU needs no file outside itself: with the unit database pointed nowhere (the FMU's own
 * copy of the unit code has not read it yet) it instantiates and runs, since its parameters are
 * SI numbers. */
static void test_no_unit_database(void **state) {
  (void)state;
  const char *old = getenv("UDUNITS2_XML_PATH");
  char *saved = old ? strdup(old) : NULL;
  assert_int_equal(setenv("UDUNITS2_XML_PATH", "/nonexistent/udunits2.xml", 1), 0);
  logbook lb = {0};
  fmi3Instance c = cs_new(&lb, "no-units");
  cs_init(c);
  cs_run r;
  cs_reset(&r);
  for (int k = 0; k < 100; ++k) cs_step(c, k * 1e-3, 1e-3, &r, 1);
  A.FreeInstance(c);
  if (saved) setenv("UDUNITS2_XML_PATH", saved, 1);
  else unsetenv("UDUNITS2_XML_PATH");
  free(saved);
  assert_int_equal(lb.errors, 0);
  assert_true(r.dx_max <= 1e-4);
}

int main(void) {
  const struct CMUnitTest tests[] = {
      cmocka_unit_test(test_no_unit_database), /* first: before an instance reads anything */
      cmocka_unit_test(test_me_fixed_step), cmocka_unit_test(test_me_cvode),
      cmocka_unit_test(test_cs), cmocka_unit_test(test_two_instances),
      cmocka_unit_test(test_misuse), cmocka_unit_test(test_external_commands),
      cmocka_unit_test(test_cs_circuit), cmocka_unit_test(test_cs_proportional),
      cmocka_unit_test(test_tunable_between_steps),
      cmocka_unit_test(test_me_external_in_event_mode), cmocka_unit_test(test_free_everywhere),
  };
  return cmocka_run_group_tests(tests, setup, teardown);
}
