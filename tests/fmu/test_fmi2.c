/*
 * The drive's FMI 2.0 FMU (`pneudrive fmu --fmi 2`) through the importer of tests/fmu/: the
 * description read and checked as for FMI 3.0, then the reference cycle with Model Exchange
 * (Heun's method at a fixed 10 µs step, crossings located by bisection inside the step; and
 * CVODE with its root finder) and with Co-Simulation (1 ms steps), against pneu_sim_run: the command times B, D and the stop
 * within the importer's step, x within 1e-4 m and the chamber pressures within 1 % (CS); and
 * misuse (unknown value reference, a constant, a wrong state, NULL) -> fmi2Error, logged.
 */
#include "importer.h"

#include <dlfcn.h>
#include <stdarg.h>

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include "fmu/fmi2FunctionTypes.h"

typedef struct api {
  void *so;
#define F_(name) fmi2##name##TYPE *name;
  F_(GetVersion) F_(GetTypesPlatform) F_(Instantiate) F_(FreeInstance) F_(SetupExperiment)
  F_(EnterInitializationMode) F_(ExitInitializationMode) F_(Terminate) F_(Reset) F_(GetReal)
  F_(SetReal) F_(GetInteger) F_(SetInteger) F_(GetBoolean) F_(EnterEventMode)
  F_(NewDiscreteStates) F_(EnterContinuousTimeMode) F_(CompletedIntegratorStep) F_(SetTime)
  F_(SetContinuousStates) F_(GetDerivatives) F_(GetEventIndicators) F_(GetContinuousStates)
  F_(DoStep) F_(GetRealStatus) F_(GetNominalsOfContinuousStates)
#undef F_
} api;

typedef struct logbook {
  int errors, messages;
  char last[1024];
} logbook;

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status,
                   fmi2String category, fmi2String message, ...) {
  logbook *lb = env;
  (void)name;
  (void)category;
  va_list ap;
  va_start(ap, message);
  vsnprintf(lb->last, sizeof lb->last, message, ap);
  va_end(ap);
  lb->messages++;
  if (status >= fmi2Error) lb->errors++;
}

static imp_fmu fmu;
static api A;
static char uri[700];
static pneu_params ref_params;
static pneu_trace ref_tr;
static pneu_result ref;

static int setup(void **state) {
  (void)state;
  imp_open(&fmu, "paper.json", "--fmi 2");
  assert_int_equal(fmu.fmi, 2);
  snprintf(uri, sizeof uri, "file://%s", fmu.resources);
  A.so = dlopen(fmu.so, RTLD_NOW | RTLD_LOCAL);
  if (!A.so) {
    print_error("dlopen %s: %s\n", fmu.so, dlerror());
    return -1;
  }
#define F_(name)                                                                  \
  *(void **)(&A.name) = dlsym(A.so, "fmi2" #name);                                \
  if (!A.name) {                                                                  \
    print_error("fmi2" #name " is not exported\n");                              \
    return -1;                                                                    \
  }
  F_(GetVersion) F_(GetTypesPlatform) F_(Instantiate) F_(FreeInstance) F_(SetupExperiment)
  F_(EnterInitializationMode) F_(ExitInitializationMode) F_(Terminate) F_(Reset) F_(GetReal)
  F_(SetReal) F_(GetInteger) F_(SetInteger) F_(GetBoolean) F_(EnterEventMode)
  F_(NewDiscreteStates) F_(EnterContinuousTimeMode) F_(CompletedIntegratorStep) F_(SetTime)
  F_(SetContinuousStates) F_(GetDerivatives) F_(GetEventIndicators) F_(GetContinuousStates)
  F_(DoStep) F_(GetRealStatus) F_(GetNominalsOfContinuousStates)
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

#define OK(call) assert_int_equal((call), fmi2OK)

static fmi2Component instantiate(fmi2Type type, logbook *lb, const fmi2CallbackFunctions *cb) {
  (void)lb;
  fmi2Component c = A.Instantiate("drive", type, fmu.token, uri, cb, fmi2False, fmi2False);
  assert_non_null(c);
  OK(A.SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2True, ref.t_end));
  OK(A.EnterInitializationMode(c));
  OK(A.ExitInitializationMode(c));
  return c;
}

static void check_times(const double *t_stage, double tol, const char *how) {
  const int stage[] = {2, 4, 5}, cmd[] = {1, 3, 4};
  for (int k = 0; k < 3; ++k) {
    print_message("%s: stage %d at %.7f s, pneu_sim_run %.7f s (tol %.2g s)\n", how, stage[k],
                  t_stage[stage[k]], ref.t_cmd[cmd[k]], tol);
    assert_close(t_stage[stage[k]], ref.t_cmd[cmd[k]], tol);
  }
}

typedef struct me {
  fmi2Component c;
  size_t n, ng;
  double t, x[64], g[64], t_stage[6];
  unsigned vr_stage;
} me;

static void stage_at(me *s) {
  fmi2Integer st = 0;
  OK(A.GetInteger(s->c, &s->vr_stage, 1, &st));
  if (st >= 1 && st <= 5 && isnan(s->t_stage[st])) s->t_stage[st] = s->t;
}

static void events(me *s) {
  fmi2EventInfo info = {.newDiscreteStatesNeeded = fmi2True};
  int changed = 0, k = 0;
  while (info.newDiscreteStatesNeeded) {
    OK(A.NewDiscreteStates(s->c, &info));
    changed |= info.valuesOfContinuousStatesChanged;
    assert_true(++k < 100);
  }
  if (changed) OK(A.GetContinuousStates(s->c, s->x, s->n));
  stage_at(s);
}

static void heun(me *s, double h, double *x1, double *g1) {
  double k1[64], k2[64], xp[64];
  OK(A.SetTime(s->c, s->t));
  OK(A.SetContinuousStates(s->c, s->x, s->n));
  OK(A.GetDerivatives(s->c, k1, s->n));
  for (size_t i = 0; i < s->n; ++i) xp[i] = s->x[i] + h * k1[i];
  OK(A.SetTime(s->c, s->t + h));
  OK(A.SetContinuousStates(s->c, xp, s->n));
  OK(A.GetDerivatives(s->c, k2, s->n));
  for (size_t i = 0; i < s->n; ++i) x1[i] = s->x[i] + 0.5 * h * (k1[i] + k2[i]);
  OK(A.SetContinuousStates(s->c, x1, s->n));
  OK(A.GetEventIndicators(s->c, g1, s->ng));
}

static int crossed(const double *g0, const double *g1, size_t n) {
  for (size_t i = 0; i < n; ++i)
    if ((g0[i] < 0 && g1[i] >= 0) || (g0[i] > 0 && g1[i] <= 0)) return 1;
  return 0;
}

static void test_me(void **state) {
  (void)state;
  logbook lb = {0};
  const fmi2CallbackFunctions cb = {logger, calloc, free, NULL, &lb};
  me s;
  memset(&s, 0, sizeof s);
  for (int i = 0; i < 6; ++i) s.t_stage[i] = NAN;
  s.vr_stage = imp_vr(&fmu, "stage");
  s.n = (size_t)fmu.nstates;
  s.ng = (size_t)fmu.nindicators;
  assert_true(s.n > 0 && s.ng > 0);
  s.c = instantiate(fmi2ModelExchange, &lb, &cb);
  OK(A.GetContinuousStates(s.c, s.x, s.n));
  events(&s);
  OK(A.EnterContinuousTimeMode(s.c));
  OK(A.GetEventIndicators(s.c, s.g, s.ng));
  const double h = 1e-5;
  double x1[64], g1[64];
  int nev = 0;
  while (s.t < ref.t_end - 1e-12) {
    const double step = fmin(h, ref.t_end - s.t);
    heun(&s, step, x1, g1);
    if (crossed(s.g, g1, s.ng)) {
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
      OK(A.EnterEventMode(s.c));
      events(&s);
      ++nev;
      OK(A.EnterContinuousTimeMode(s.c));
      OK(A.SetContinuousStates(s.c, s.x, s.n));
      OK(A.GetEventIndicators(s.c, s.g, s.ng));
      continue;
    }
    s.t += step;
    memcpy(s.x, x1, s.n * sizeof *x1);
    memcpy(s.g, g1, s.ng * sizeof *g1);
    fmi2Boolean enter, term;
    OK(A.CompletedIntegratorStep(s.c, fmi2True, &enter, &term));
    stage_at(&s);
  }
  print_message("FMI 2 ME: %d events, x_end = %.7f m, pneu_sim_run %.7f m\n", nev, s.x[0],
                ref.x_stop);
  check_times(s.t_stage, h, "FMI 2 ME fixed step");
  assert_close(s.x[0], ref.x_stop, 1e-4);
  OK(A.Terminate(s.c));
  A.FreeInstance(s.c);
  assert_int_equal(lb.errors, 0);
}

/* Model Exchange with CVODE and its root finder on the FMU's indicators. */
static int cv_rhs(sunrealtype t, N_Vector y, N_Vector yd, void *ud) {
  me *s = ud;
  return A.SetTime(s->c, t) || A.SetContinuousStates(s->c, N_VGetArrayPointer(y), s->n) ||
                 A.GetDerivatives(s->c, N_VGetArrayPointer(yd), s->n)
             ? -1
             : 0;
}
static int cv_roots(sunrealtype t, N_Vector y, sunrealtype *g, void *ud) {
  me *s = ud;
  return A.SetTime(s->c, t) || A.SetContinuousStates(s->c, N_VGetArrayPointer(y), s->n) ||
                 A.GetEventIndicators(s->c, g, s->ng)
             ? -1
             : 0;
}

static void test_me_cvode(void **state) {
  (void)state;
  logbook lb = {0};
  const fmi2CallbackFunctions cb = {logger, calloc, free, NULL, &lb};
  me s;
  memset(&s, 0, sizeof s);
  for (int i = 0; i < 6; ++i) s.t_stage[i] = NAN;
  s.vr_stage = imp_vr(&fmu, "stage");
  s.n = (size_t)fmu.nstates;
  s.ng = (size_t)fmu.nindicators;
  s.c = instantiate(fmi2ModelExchange, &lb, &cb);
  OK(A.GetContinuousStates(s.c, s.x, s.n));
  events(&s);
  OK(A.EnterContinuousTimeMode(s.c));
  SUNContext ctx;
  assert_true(SUNContext_Create(NULL, &ctx) >= 0);
  N_Vector y = N_VNew_Serial((sunindextype)s.n, ctx), atol = N_VClone(y);
  memcpy(N_VGetArrayPointer(y), s.x, s.n * sizeof(double));
  OK(A.GetNominalsOfContinuousStates(s.c, N_VGetArrayPointer(atol), s.n));
  N_VScale(1e-8, atol, atol);
  void *cv = CVodeCreate(CV_BDF, ctx);
  SUNMatrix J = SUNDenseMatrix((sunindextype)s.n, (sunindextype)s.n, ctx);
  SUNLinearSolver LS = SUNLinSol_Dense(y, J, ctx);
  assert_true(CVodeInit(cv, cv_rhs, 0.0, y) >= 0 && CVodeSetUserData(cv, &s) >= 0 &&
              CVodeSVtolerances(cv, 1e-8, atol) >= 0 && CVodeSetLinearSolver(cv, LS, J) >= 0 &&
              CVodeRootInit(cv, (int)s.ng, cv_roots) >= 0 &&
              CVodeSetMaxNumSteps(cv, 100000) >= 0 && CVodeSetNoInactiveRootWarn(cv) >= 0);
  double tout = 1e-3;
  while (s.t < ref.t_end - 1e-12) {
    double t;
    const int flag = CVode(cv, fmin(tout, ref.t_end), y, &t, CV_NORMAL);
    assert_true(flag >= 0);
    s.t = t;
    memcpy(s.x, N_VGetArrayPointer(y), s.n * sizeof(double));
    OK(A.SetTime(s.c, t));
    OK(A.SetContinuousStates(s.c, s.x, s.n));
    if (flag == CV_ROOT_RETURN) {
      OK(A.EnterEventMode(s.c));
      events(&s);
      OK(A.EnterContinuousTimeMode(s.c));
      memcpy(N_VGetArrayPointer(y), s.x, s.n * sizeof(double));
      assert_true(CVodeReInit(cv, t, y) >= 0);
    } else {
      stage_at(&s);
      tout += 1e-3;
    }
  }
  check_times(s.t_stage, 1e-5, "FMI 2 ME CVODE");
  assert_close(s.x[0], ref.x_stop, 1e-5);
  CVodeFree(&cv);
  SUNLinSolFree(LS);
  SUNMatDestroy(J);
  N_VDestroy(y);
  N_VDestroy(atol);
  SUNContext_Free(&ctx);
  OK(A.Terminate(s.c));
  A.FreeInstance(s.c);
  assert_int_equal(lb.errors, 0);
}

static void test_cs(void **state) {
  (void)state;
  logbook lb = {0};
  const fmi2CallbackFunctions cb = {logger, calloc, free, NULL, &lb};
  fmi2Component c = instantiate(fmi2CoSimulation, &lb, &cb);
  const unsigned vr[] = {imp_vr(&fmu, "x_m"), imp_vr(&fmu, "p1_Pa"), imp_vr(&fmu, "p2_Pa")},
                 vs = imp_vr(&fmu, "stage");
  const double h = 1e-3;
  double t_stage[6], dx = 0, dp = 0, v[3];
  for (int i = 0; i < 6; ++i) t_stage[i] = NAN;
  const int n = (int)floor(ref.t_end / h + 1e-9);
  for (int k = 0; k < n; ++k) {
    OK(A.DoStep(c, k * h, h, fmi2True));
    const double t = (k + 1) * h;
    fmi2Integer st;
    OK(A.GetReal(c, vr, 3, v));
    OK(A.GetInteger(c, &vs, 1, &st));
    if (st >= 1 && st <= 5 && isnan(t_stage[st])) t_stage[st] = t;
    dx = fmax(dx, fabs(v[0] - pneu_trace_value_at(&ref_tr, PNEU_COL_X, t)));
    const double p1 = pneu_trace_value_at(&ref_tr, PNEU_COL_P1, t),
                 p2 = pneu_trace_value_at(&ref_tr, PNEU_COL_P2, t);
    dp = fmax(dp, fmax(fabs(v[1] - p1) / p1, fabs(v[2] - p2) / p2));
  }
  fmi2Real last;
  OK(A.GetRealStatus(c, fmi2LastSuccessfulTime, &last));
  assert_close(last, n * h, 1e-9);
  print_message("FMI 2 CS 1 ms: max |x - x_ref| = %.3g m, max |p - p_ref|/p_ref = %.3g\n", dx, dp);
  assert_true(dx <= 1e-4);
  assert_true(dp <= 0.01);
  check_times(t_stage, h, "FMI 2 CS 1 ms");
  OK(A.Terminate(c));
  A.FreeInstance(c);
  assert_int_equal(lb.errors, 0);
}

#define MISUSE(lb, call, what)                                                               \
  do {                                                                                       \
    const int before_ = (lb).errors;                                                         \
    const fmi2Status st_ = (call);                                                           \
    if (st_ != fmi2Error || (lb).errors != before_ + 1) {                                    \
      print_error("%s: status %d, %d error message(s), expected fmi2Error and one\n", what, \
                  (int)st_, (lb).errors - before_);                                          \
      fail();                                                                                \
    }                                                                                        \
  } while (0)

static void test_misuse(void **state) {
  (void)state;
  logbook lb = {0};
  const fmi2CallbackFunctions cb = {logger, calloc, free, NULL, &lb};
  assert_null(A.Instantiate("bad", fmi2ModelExchange, "{wrong}", uri, &cb, fmi2False, fmi2True));
  assert_int_equal(lb.errors, 1);
  assert_null(A.Instantiate("bad", fmi2CoSimulation, fmu.token, "http://example.org/x", &cb,
                            fmi2False, fmi2True));
  assert_int_equal(lb.errors, 2);
  assert_null(A.Instantiate("bad", fmi2CoSimulation, fmu.token, uri, NULL, fmi2False, fmi2True));
  A.FreeInstance(NULL);
  assert_int_equal(A.DoStep(NULL, 0, 1e-3, fmi2True), fmi2Error);
  lb.errors = 0;
  fmi2Component c = A.Instantiate("cs", fmi2CoSimulation, fmu.token, uri, &cb, fmi2False, fmi2True);
  assert_non_null(c);
  const unsigned bad = 77777, level = imp_vr(&fmu, "control.level"), xm = imp_vr(&fmu, "x_m");
  double v = 1;
  fmi2Integer one = 1;
  MISUSE(lb, A.GetReal(c, &xm, 1, &v), "fmi2GetReal before initialization");
  MISUSE(lb, A.DoStep(c, 0, 1e-3, fmi2True), "fmi2DoStep before initialization");
  MISUSE(lb, A.SetReal(c, &bad, 1, &v), "fmi2SetReal of an unknown value reference");
  MISUSE(lb, A.SetInteger(c, &level, 1, &one), "fmi2SetInteger of a constant");
  MISUSE(lb, A.SetReal(c, &xm, 1, NULL), "fmi2SetReal NULL");
  OK(A.SetupExperiment(c, fmi2False, 0, 0, fmi2False, 0));
  OK(A.EnterInitializationMode(c));
  OK(A.ExitInitializationMode(c));
  MISUSE(lb, A.EnterEventMode(c), "fmi2EnterEventMode on Co-Simulation");
  MISUSE(lb, A.DoStep(c, 1.0, 1e-3, fmi2True), "fmi2DoStep at the wrong time");
  MISUSE(lb, A.GetContinuousStates(c, &v, 1), "fmi2GetContinuousStates in step mode");
  OK(A.DoStep(c, 0, 1e-3, fmi2True));
  OK(A.Terminate(c));
  MISUSE(lb, A.DoStep(c, 1e-3, 1e-3, fmi2True), "fmi2DoStep after fmi2Terminate");
  A.FreeInstance(c);
  assert_string_equal(A.GetVersion(), "2.0");
  assert_string_equal(A.GetTypesPlatform(), "default");
}

int main(void) {
  const struct CMUnitTest tests[] = {cmocka_unit_test(test_me), cmocka_unit_test(test_me_cvode),
                                     cmocka_unit_test(test_cs),
                                     cmocka_unit_test(test_misuse)};
  return cmocka_run_group_tests(tests, setup, teardown);
}
