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
 * a logged message. Here are the FMI 3 calls; the host and the comparisons are importer.c's.
 */
#include "importer.h"

#include "fmu/fmi3FunctionTypes.h"

#define FMI3_API(F_)                                                                          \
  F_(GetVersion) F_(InstantiateModelExchange) F_(InstantiateCoSimulation) F_(FreeInstance)    \
  F_(EnterInitializationMode) F_(ExitInitializationMode) F_(EnterEventMode) F_(Terminate)     \
  F_(Reset) F_(GetFloat64) F_(SetFloat64) F_(GetInt32) F_(SetInt32) F_(GetBoolean)            \
  F_(SetBoolean) F_(UpdateDiscreteStates) F_(EnterContinuousTimeMode)                         \
  F_(CompletedIntegratorStep) F_(SetTime) F_(SetContinuousStates)                             \
  F_(GetContinuousStateDerivatives) F_(GetEventIndicators) F_(GetContinuousStates)            \
  F_(GetNominalsOfContinuousStates) F_(GetNumberOfEventIndicators)                            \
  F_(GetNumberOfContinuousStates) F_(DoStep) F_(GetString) F_(EnterStepMode)                  \
  F_(InstantiateScheduledExecution) F_(SetDebugLogging) F_(GetFMUState) F_(SetFMUState)       \
  F_(FreeFMUState) F_(SerializedFMUStateSize) F_(GetDirectionalDerivative)

typedef struct api {
  void *so;
#define F_(name) fmi3##name##TYPE *name;
  FMI3_API(F_)
#undef F_
} api;

static void logger(fmi3InstanceEnvironment env, fmi3Status status, fmi3String category,
                   fmi3String message) {
  imp_logbook *lb = env;
  (void)category;
  lb->messages++;
  if (status >= fmi3Error) lb->errors++;
  snprintf(lb->last, sizeof lb->last, "%s", message);
}

static imp_fmu fmu;
static api A;
static imp_ref ref;

#define F_(name) {"fmi3" #name, (void **)&A.name},
static const imp_sym fmi3_syms[] = {FMI3_API(F_)};
#undef F_

static int setup(void **state) {
  (void)state;
  return imp_setup(&fmu, &A.so, &ref, "paper.json", "", 3, fmi3_syms, sizeof fmi3_syms / sizeof *fmi3_syms);
}

static int teardown(void **state) {
  (void)state;
  imp_teardown(&fmu, A.so, &ref);
  return 0;
}

#define OK(call) assert_int_equal((call), fmi3OK)

/* ---- Model Exchange: the FMI 3 calls of importer.c's host --------------------------------- */

static int me_set(imp_me *s, double t, const double *x) {
  const fmi3Status st = A.SetTime(s->inst, t);
  return st ? (int)st : (int)A.SetContinuousStates(s->inst, x, s->n);
}
static int me_derivatives(imp_me *s, double *dx) {
  return A.GetContinuousStateDerivatives(s->inst, dx, s->n);
}
static int me_indicators(imp_me *s, double *g) { return A.GetEventIndicators(s->inst, g, s->ng); }
static int me_states(imp_me *s, double *x) { return A.GetContinuousStates(s->inst, x, s->n); }
static int me_nominals(imp_me *s, double *x) {
  return A.GetNominalsOfContinuousStates(s->inst, x, s->n);
}
static int me_mode(imp_me *s, int event) {
  return event ? A.EnterEventMode(s->inst) : A.EnterContinuousTimeMode(s->inst);
}
static int me_stage(imp_me *s) {
  fmi3Int32 stage = 0;
  OK(A.GetInt32(s->inst, &s->vr_stage, 1, &stage, 1));
  return stage;
}
static int me_iterate(imp_me *s) {
  fmi3Boolean need = fmi3True, term, nom, vals, defined;
  fmi3Float64 next;
  int changed = 0, k = 0;
  while (need) {
    OK(A.UpdateDiscreteStates(s->inst, &need, &term, &nom, &vals, &defined, &next));
    changed |= (vals ? IMP_VALUES_CHANGED : 0) | (nom ? IMP_NOMINALS_CHANGED : 0);
    assert_true(++k < 100);
    assert_false(term);
  }
  return changed;
}
static void me_completed(imp_me *s) {
  fmi3Boolean enter, term;
  OK(A.CompletedIntegratorStep(s->inst, fmi3True, &enter, &term));
}

static int me_directional(imp_me *s, const unsigned *u, size_t nu, const unsigned *k, size_t nk,
                          const double *seed, double *sens) {
  return A.GetDirectionalDerivative(s->inst, u, nu, k, nk, seed, nk, sens, nu);
}
static int me_reals(imp_me *s, const unsigned *vr, size_t n, double *v) {
  return A.GetFloat64(s->inst, vr, n, v, n);
}

static const imp_me_ops me_ops = {me_set,  me_derivatives, me_indicators, me_states, me_nominals,
                                  me_mode, me_iterate,     me_stage,      me_completed,
                                  me_directional, me_reals};

/* A Model Exchange instance NAME; with external_commands on if external. */
static void me_new(imp_me *s, const char *name, int external) {
  imp_me_init(s, &me_ops, &fmu);
  s->inst = A.InstantiateModelExchange(name, fmu.token, fmu.resources, fmi3False, fmi3False,
                                       &s->lb, logger);
  assert_non_null(s->inst);
  OK(A.GetNumberOfContinuousStates(s->inst, &s->n));
  OK(A.GetNumberOfEventIndicators(s->inst, &s->ng));
  assert_int_equal((int)s->n, fmu.nstates);
  assert_int_equal((int)s->ng, fmu.nindicators);
  if (external) {
    const unsigned ext = imp_vr(&fmu, "external_commands");
    const fmi3Boolean on = fmi3True;
    OK(A.SetBoolean(s->inst, &ext, 1, &on, 1));
  }
  OK(A.EnterInitializationMode(s->inst, fmi3False, 0.0, 0.0, fmi3False, 0.0));
  OK(A.ExitInitializationMode(s->inst));
  imp_me_begin(s);
}

/* ---- Model Exchange, fixed step ----------------------------------------------------------- */

static void test_me_fixed_step(void **state) {
  (void)state;
  const double h = 1e-5;
  imp_me s;
  me_new(&s, "me", 0);
  long events, resets;
  imp_me_fixed_step(&s, h, ref.run.t_end, &events, &resets);
  print_message("ME fixed step h = %g s: %ld events (%ld reset a state)\n", h, events, resets);
  assert_true(events >= 3 && resets >= 1); /* B, D, the stick at rest at least */
  imp_me_check(&s, &ref.run, events, h, 1e-4, "ME fixed step");
  OK(A.Terminate(s.inst));
  A.FreeInstance(s.inst);
  assert_int_equal(s.lb.errors, 0);
}

/* ---- Model Exchange, CVODE ---------------------------------------------------------------- */

static void test_me_cvode(void **state) {
  (void)state;
  imp_me s;
  me_new(&s, "me", 0);
  long events;
  imp_me_cvode(&s, ref.run.t_end, 1e-3, &events);
  /* CVODE locates the roots; the difference is the two runs' tolerances */
  imp_me_check(&s, &ref.run, events, 1e-5, 1e-5, "ME CVODE");
  OK(A.Terminate(s.inst));
  A.FreeInstance(s.inst);
  assert_int_equal(s.lb.errors, 0);
}

/* ---- Co-Simulation ------------------------------------------------------------------------ */

static fmi3Instance cs_new(imp_logbook *lb, const char *name) {
  fmi3Instance c = A.InstantiateCoSimulation(name, fmu.token, fmu.resources, fmi3False, fmi3False,
                                             fmi3False, fmi3False, NULL, 0, lb, logger, NULL);
  assert_non_null(c);
  return c;
}

static void cs_init(fmi3Instance c) {
  OK(A.EnterInitializationMode(c, fmi3False, 0.0, 0.0, fmi3True, ref.run.t_end));
  OK(A.ExitInitializationMode(c));
}

/* An initialized instance NAME logging into lb, r cleared for its run. */
static fmi3Instance cs_start(imp_logbook *lb, const char *name, imp_cs_run *r) {
  fmi3Instance c = cs_new(lb, name);
  cs_init(c);
  imp_cs_reset(r);
  return c;
}

/* One communication step and (compare) the comparison with the reference trace at its end. */
static void cs_step(fmi3Instance c, double t, double h, imp_cs_run *r, int compare) {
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
  imp_cs_seen(r, compare ? &ref.tr : NULL, t + h, v, stage);
}

/* Co-Simulation steps of h from 0 to the reference run's end, each compared with its trace. */
static void cs_run_to_end(fmi3Instance c, double h, imp_cs_run *r) {
  const int n = (int)floor(ref.run.t_end / h + 1e-9);
  for (int k = 0; k < n; ++k) cs_step(c, k * h, h, r, 1);
}

static void test_cs(void **state) {
  (void)state;
  imp_logbook lb = {0};
  imp_cs_run r;
  fmi3Instance c = cs_start(&lb, "cs", &r);
  const double h = 1e-3;
  cs_run_to_end(c, h, &r);
  imp_cs_check(&r, ref.run.x_stop, "CS 1 ms");
  imp_check_times(&ref.run, r.t_stage, h, "CS 1 ms (end of the step seeing it)");
  OK(A.Terminate(c));
  A.FreeInstance(c);
  assert_int_equal(lb.errors, 0);
}

/* Two instances at once, one with a later slow-down point: the other's run is the one it gives
 * alone (no shared state), the moved one slows down later. */
static void test_two_instances(void **state) {
  (void)state;
  imp_logbook la = {0}, lb = {0}, lc = {0};
  const double h = 1e-3;
  const int n = 500;
  imp_cs_run alone, ra, rb;
  imp_cs_reset(&alone);
  imp_cs_reset(&ra);
  imp_cs_reset(&rb);
  fmi3Instance c = cs_new(&lc, "alone");
  cs_init(c);
  for (int k = 0; k < n; ++k) cs_step(c, k * h, h, &alone, 0);
  A.FreeInstance(c);
  fmi3Instance a = cs_new(&la, "a"), b = cs_new(&lb, "b");
  const unsigned vr_slow = imp_vr(&fmu, "control.x_slow");
  const double later = ref.params.control.x_slow + 0.01;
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

#define MISUSE(lb, call, what) IMP_MISUSE(lb, call, fmi3Error, what)

static void test_misuse(void **state) {
  (void)state;
  imp_logbook lb = {0};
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
  assert_close(v, ref.params.carriage.x_init, 1e-3); /* the initial position */
  MISUSE(lb, A.GetFloat64(m, &xm, 1, NULL, 1), "GetFloat64 NULL values");
  OK(A.ExitInitializationMode(m));
  /* Event Mode: a fixed parameter cannot change, a tunable one and a discrete input can */
  MISUSE(lb, A.SetFloat64(m, &bore, 1, &v, 1), "SetFloat64 of a fixed parameter in Event Mode");
  const double x_slow = ref.params.control.x_slow;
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
  imp_logbook lb = {0};
  fmi3Instance c = cs_new(&lb, "external");
  const unsigned ext = imp_vr(&fmu, "external_commands"), sup = imp_vr(&fmu, "cmd_supply"),
                 drn = imp_vr(&fmu, "cmd_drain"), dfs = imp_vr(&fmu, "cmd_drain_fast"),
                 brk = imp_vr(&fmu, "cmd_brake"), stopped = imp_vr(&fmu, "stopped");
  const fmi3Boolean on = fmi3True;
  OK(A.SetBoolean(c, &ext, 1, &on, 1));
  cs_init(c);
  const double h = 1e-3;
  imp_cs_run r;
  imp_cs_reset(&r);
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
                "(the PLC's cycle: %.4f m)\n", x_cmd, k * h, r.x_end, ref.run.x_stop);
  assert_true(at_rest);
  assert_close(r.t_stage[4], 0.201, 1e-9); /* the step after the commands sees D */
  assert_lt(x_cmd, r.x_end);
  assert_lt(r.x_end, ref.run.x_stop - 0.05);
  A.FreeInstance(c);
  assert_int_equal(lb.errors, 0);
}

/* Another drive in Co-Simulation at 1 ms against its pneu_sim_run, same tolerances; with set
 * ("KEY=VALUE", else NULL) the parameter KEY of the FMU set to VALUE before initialization and
 * the reference run with --set KEY=VALUE. */
static void cs_config(const char *config, const char *set) {
  imp_fmu *cf = calloc(1, sizeof *cf);
  assert_non_null(cf);
  struct {
    fmi3InstantiateCoSimulationTYPE *inst;
    fmi3DoStepTYPE *step;
    fmi3GetFloat64TYPE *get;
    fmi3SetFloat64TYPE *put;
    fmi3EnterInitializationModeTYPE *enter;
    fmi3ExitInitializationModeTYPE *leave;
    fmi3FreeInstanceTYPE *release;
  } F;
  const imp_sym syms[] = {{"fmi3InstantiateCoSimulation", (void **)&F.inst},
                          {"fmi3DoStep", (void **)&F.step},
                          {"fmi3GetFloat64", (void **)&F.get},
                          {"fmi3SetFloat64", (void **)&F.put},
                          {"fmi3EnterInitializationMode", (void **)&F.enter},
                          {"fmi3ExitInitializationMode", (void **)&F.leave},
                          {"fmi3FreeInstance", (void **)&F.release}};
  void *so = NULL;
  imp_ref rr;
  assert_int_equal(imp_setup(cf, &so, &rr, config, "--interface cs", 3, syms, 7), 0);
  assert_false(cf->has_me);
  imp_logbook lb = {0};
  fmi3Instance c = F.inst("circuit", cf->token, cf->resources, fmi3False, fmi3False, fmi3False,
                          fmi3False, NULL, 0, &lb, logger, NULL);
  assert_non_null(c);
  if (set) {
    char key[96];
    const char *eq = strchr(set, '=');
    assert_non_null(eq);
    snprintf(key, sizeof key, "%.*s", (int)(eq - set), set);
    const unsigned vk = imp_vr(cf, key);
    const double value = strtod(eq + 1, NULL);
    OK(F.put(c, &vk, 1, &value, 1));
    pneu_error err;
    assert_int_equal(pneu_params_set(&rr.params, set, &err), PNEU_OK);
    imp_ref_free(&rr);
    run_cycle(&rr.params, &rr.tr, &rr.run);
  }
  OK(F.enter(c, fmi3False, 0, 0, fmi3False, 0));
  OK(F.leave(c));
  const unsigned vr[] = {imp_vr(cf, "x_m"), imp_vr(cf, "p1_Pa"), imp_vr(cf, "p2_Pa"),
                         imp_vr(cf, "dd_slow_Pa")};
  const double h = 1e-3;
  double ddd = 0, v[4];
  imp_cs_run r;
  imp_cs_reset(&r);
  const int n = (int)floor(rr.run.t_end / h + 1e-9);
  for (int k = 0; k < n; ++k) {
    fmi3Boolean ev, term, early;
    fmi3Float64 last;
    OK(F.step(c, k * h, h, fmi3True, &ev, &term, &early, &last));
    OK(F.get(c, vr, 4, v, 4));
    const double t = (k + 1) * h;
    imp_cs_seen(&r, &rr.tr, t, v, 0);
    /* the sensor output ДД = P3 - P4 of the reference, within 1 % of the supply pressure */
    ddd = fmax(ddd, fabs(v[3] - (pneu_trace_value_at(&rr.tr, PNEU_COL_P3, t) -
                                 pneu_trace_value_at(&rr.tr, PNEU_COL_P4, t))));
  }
  char how[128];
  snprintf(how, sizeof how, "%s%s%s, CS 1 ms", config, set ? ", " : "", set ? set : "");
  imp_cs_check(&r, rr.run.x_stop, how);
  print_message("%s: max |ДД - (P3 - P4)_ref| = %.3g Pa\n", config, ddd);
  assert_true(ddd <= 0.01 * rr.params.gas.p_supply);
  F.release(c);
  assert_int_equal(lb.errors, 0);
  imp_teardown(cf, so, &rr);
  free(cf);
}

/* The circuit level (jet sensor, four spools, pilot). */
static void test_cs_circuit(void **state) {
  (void)state;
  cs_config("paper_circuit.json", NULL);
}

/* The proportional Р2 with the afe strategy (its spool a state, its ramps and dead band
 * events). */
static void test_cs_proportional(void **state) {
  (void)state;
  cs_config("afe.json", NULL);
}

/* A tunable parameter between steps: the slow-down point moved 20 mm further at 0.1 s (before
 * the carriage reaches it) delays B; a fixed one is refused in Step Mode. */
static void test_tunable_between_steps(void **state) {
  (void)state;
  imp_logbook lb = {0};
  imp_cs_run r;
  fmi3Instance c = cs_start(&lb, "tunable", &r);
  const double h = 1e-3;
  const unsigned slow = imp_vr(&fmu, "control.x_slow"), bore = imp_vr(&fmu, "cylinder.bore");
  int k = 0;
  for (; k < 100; ++k) cs_step(c, k * h, h, &r, 0);
  const double later = ref.params.control.x_slow + 0.02, d = 0.05;
  OK(A.SetFloat64(c, &slow, 1, &later, 1));
  MISUSE(lb, A.SetFloat64(c, &bore, 1, &d, 1), "SetFloat64 of a fixed parameter in Step Mode");
  for (; k < 600; ++k) cs_step(c, k * h, h, &r, 0);
  print_message("x_slow + 20 mm at 0.1 s: B at %.3f s (the file's x_slow: %.4f s)\n",
                r.t_stage[2], ref.run.t_cmd[1]);
  assert_lt(ref.run.t_cmd[1] + 0.01, r.t_stage[2]); /* 20 mm at about 1 m/s: 20 ms later */
  A.FreeInstance(c);
  assert_int_equal(lb.errors, 1);
}

/* Model Exchange with external commands: cmd_brake (and the supply and drain closed) set in
 * Event Mode at 0.2 s: the update applies them (stage D) and the carriage stops short. */
static void test_me_external_in_event_mode(void **state) {
  (void)state;
  imp_me s;
  me_new(&s, "me-ext", 1);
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
      imp_me_iterate(&s);
      OK(A.EnterContinuousTimeMode(s.inst));
      OK(A.GetEventIndicators(s.inst, s.g, s.ng));
      commanded = 1;
    }
    imp_me_heun(&s, h, x1, g1);
    s.t += h;
    memcpy(s.x, x1, s.n * sizeof *x1);
    if (imp_crossed(s.g, g1, s.ng)) { /* taken at the step here: only the rest matters */
      imp_me_event(&s);
    } else {
      memcpy(s.g, g1, s.ng * sizeof *g1);
    }
  }
  print_message("ME external: D at %.5f s, at rest at %.5f s, x = %.4f m\n", s.t_stage[4],
                s.t_stage[5], s.x[0]);
  assert_true(isnan(s.t_stage[2]));          /* no B from the PLC */
  assert_close(s.t_stage[4], 0.2, 1e-9);     /* D when the inputs were set */
  assert_false(isnan(s.t_stage[5]));         /* and at rest after */
  assert_lt(s.x[0], ref.run.x_stop - 0.05);
  A.FreeInstance(s.inst);
  assert_int_equal(s.lb.errors, 0);
}

/* An instance's own parameters are the FMU's parameters (issue 23 item 1): the FMU of
 * tests/data/inline_params.json (a third muffler g3 on chamber 2's exhaust, its ISO 6358 C
 * inline, pneu_params has no field for it) exposes netlist.g3.C with its type's unit, range and
 * the file's value as start, the flow law as a constant; set to 2 l/(s.bar) before
 * initialization, the Co-Simulation run at 1 ms is pneu_sim_run of the file with --set
 * netlist.g3.C=2e-8 (cs_config: x within 1e-4 m, pressures 1 %, ДД 1 % of the supply) and
 * stops earlier than the file's (a freer exhaust); out of its range it is refused. */
static void test_instance_parameters(void **state) {
  (void)state;
  imp_fmu *cf = calloc(1, sizeof *cf);
  assert_non_null(cf);
  void *so = NULL;
  api F;
#define F_(name) {"fmi3" #name, (void **)&F.name},
  const imp_sym syms[] = {FMI3_API(F_)};
#undef F_
  imp_ref file;
  const char *config = "../tests/data/inline_params.json";
  assert_int_equal(imp_setup(cf, &so, &file, config, "--interface cs", 3, syms,
                             sizeof syms / sizeof *syms), 0);
  const imp_var *v = imp_find(cf, "netlist.g3.C"), *law = imp_find(cf, "netlist.g3.law");
  assert_non_null(v);
  assert_non_null(law);
  assert_string_equal(v->causality, "parameter");
  assert_string_equal(v->variability, "fixed");
  assert_string_equal(v->unit, "m^3/(s.Pa)");
  assert_true(v->has_min && v->has_max && v->min == 0 && v->max == 1e-5);
  pneu_param_info in;
  assert_int_equal(pneu_param_lookup(&file.params, "netlist.g3.C", &in), 1);
  assert_true(v->has_start && v->start == *(double *)pneu_param_ptr(&file.params, &in));
  assert_rel(v->start, 0.4e-8, 1e-12); /* 0.4 l/(s.bar) in the file */
  assert_string_equal(law->type, "Int32");
  assert_string_equal(law->variability, "constant");
  imp_logbook lb = {0};
  fmi3Instance c = F.InstantiateCoSimulation("own", cf->token, cf->resources, fmi3False,
                                             fmi3False, fmi3False, fmi3False, NULL, 0, &lb,
                                             logger, NULL);
  assert_non_null(c);
  const unsigned vc = v->vr;
  const double bad = 1.0, C = 2e-8;
  MISUSE(lb, F.SetFloat64(c, &vc, 1, &bad, 1), "netlist.g3.C out of range");
  OK(F.SetFloat64(c, &vc, 1, &C, 1));
  OK(F.EnterInitializationMode(c, fmi3False, 0, 0, fmi3False, 0));
  OK(F.ExitInitializationMode(c));
  double got;
  OK(F.GetFloat64(c, &vc, 1, &got, 1));
  assert_true(got == C);
  F.FreeInstance(c);
  assert_int_equal(lb.errors, 1);
  imp_teardown(cf, so, &file);
  free(cf);
  /* the run with it set, against pneu_sim_run of --set netlist.g3.C=2e-8 */
  pneu_params q = file.params;
  pneu_error err;
  assert_int_equal(pneu_params_set(&q, "netlist.g3.C=2e-8", &err), PNEU_OK);
  pneu_trace tr;
  pneu_result rq;
  run_cycle(&q, &tr, &rq);
  pneu_trace_free(&tr);
  assert_lt(rq.t_stop, file.run.t_stop - 0.02); /* a freer exhaust: an earlier stop */
  cs_config(config, "netlist.g3.C=2e-8");
}

/* Terminate and FreeInstance in every state. */
static void test_free_everywhere(void **state) {
  (void)state;
  imp_logbook lb = {0};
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
  imp_logbook lb = {0};
  imp_cs_run r;
  fmi3Instance c = cs_start(&lb, "no-units", &r);
  for (int k = 0; k < 100; ++k) cs_step(c, k * 1e-3, 1e-3, &r, 1);
  A.FreeInstance(c);
  if (saved) setenv("UDUNITS2_XML_PATH", saved, 1);
  else unsetenv("UDUNITS2_XML_PATH");
  free(saved);
  assert_int_equal(lb.errors, 0);
  assert_true(r.dx_max <= 1e-4);
}

/* ---- FMU states ---------------------------------------------------------------------------- */

/* The steps k0..n-1 of h into p (compare: with the reference trace). */
static void cs_run_pass(fmi3Instance c, int k0, int n, double h, imp_cs_pass *p, int compare,
                        const imp_logbook *lb) {
  const unsigned vr[] = {imp_vr(&fmu, "x_m"), imp_vr(&fmu, "p1_Pa"), imp_vr(&fmu, "p2_Pa")};
  const unsigned vs = imp_vr(&fmu, "stage");
  imp_cs_reset(&p->r);
  for (int k = k0; k < n; ++k) {
    fmi3Boolean ev, term, early;
    fmi3Float64 last;
    const fmi3Status st = A.DoStep(c, k * h, h, fmi3True, &ev, &term, &early, &last);
    if (st != fmi3OK) print_error("DoStep at %g s: %s\n", k * h, lb->last);
    assert_int_equal(st, fmi3OK);
    double v[3];
    fmi3Int32 stage;
    OK(A.GetFloat64(c, vr, 3, v, 3));
    OK(A.GetInt32(c, &vs, 1, &stage, 1));
    imp_pass_seen(p, compare ? &ref.tr : NULL, k, h, v, stage);
  }
}

/* Co-Simulation: the state taken at t1 (after B, before the brake command D); the steps to the
 * end; the state set back and the same steps again: the outputs at every communication point
 * and the stop time are the same bit for bit, because Get and Set both restart CVODE at the same
 * (t1, y, modes), after which the same floating-point operations follow. Then the state set
 * back with the brake point moved 10 mm back (behind the carriage at t1, so D fires at the first
 * step's update): a different run (D sooner, at rest sooner); the
 * state set back once more: the first run again, bit for bit (the parameter set is undone). */
static void test_cs_fmu_state(void **state) {
  (void)state;
  assert_true(fmu.get_set_me && fmu.get_set_cs);        /* declared */
  assert_false(fmu.serialize_me || fmu.serialize_cs);   /* and serializing not */
  static imp_cs_pass first, again, moved, back;
  imp_logbook lb = {0};
  imp_cs_run r0;
  fmi3Instance c = cs_start(&lb, "cs-state", &r0);
  const double h = 1e-3;
  const int n = (int)floor(ref.run.t_end / h + 1e-9), k1 = imp_between_b_and_d(&ref.run, h);
  for (int k = 0; k < k1; ++k) cs_step(c, k * h, h, &r0, 1);
  fmi3FMUState s1 = NULL;
  OK(A.GetFMUState(c, &s1));
  assert_non_null(s1);
  cs_run_pass(c, k1, n, h, &first, 1, &lb);
  imp_cs_check(&first.r, ref.run.x_stop, "CS after GetFMUState"); /* as without it: 1e-4 m, 1 % */
  OK(A.SetFMUState(c, s1));
  cs_run_pass(c, k1, n, h, &again, 0, &lb); /* DoStep at t1 is accepted: the time is t1 again */
  const int d_again = imp_pass_differences(&first, &again, k1, n);
  print_message("CS state at t1 = %.3f s (B %.4f s, D %.4f s): %d of %d points differ after "
                "SetFMUState; stop %.6f s and %.6f s\n", k1 * h, ref.run.t_cmd[1],
                ref.run.t_cmd[3], d_again, n - k1, first.r.t_stage[5], again.r.t_stage[5]);
  assert_int_equal(d_again, 0);
  assert_false(isnan(first.r.t_stage[5]));
  assert_true(first.r.t_stage[5] == again.r.t_stage[5]);
  OK(A.SetFMUState(c, s1));
  const unsigned brake = imp_vr(&fmu, "control.x_brake");
  const double sooner = ref.params.control.x_brake - 0.01;
  OK(A.SetFloat64(c, &brake, 1, &sooner, 1));
  cs_run_pass(c, k1, n, h, &moved, 0, &lb);
  print_message("x_brake - 10 mm: D at %.4f s (%.4f s), x at the end %.5f m (%.5f m)\n",
                moved.r.t_stage[4], first.r.t_stage[4], moved.r.x_end, first.r.x_end);
  assert_lt(moved.r.t_stage[4] + h, first.r.t_stage[4]); /* D sooner */
  assert_lt(moved.r.x_end + 1e-3, first.r.x_end);        /* braked from t1: at rest sooner */
  OK(A.SetFMUState(c, s1));
  cs_run_pass(c, k1, n, h, &back, 0, &lb);
  assert_int_equal(imp_pass_differences(&first, &back, k1, n), 0);
  fmi3Float64 xb;
  OK(A.GetFloat64(c, &brake, 1, &xb, 1));
  assert_true(xb == ref.params.control.x_brake); /* the parameter is the state's again */
  OK(A.FreeFMUState(c, &s1));
  assert_null(s1);
  OK(A.Terminate(c));
  A.FreeInstance(c);
  assert_int_equal(lb.errors, 0);
}

/* Model Exchange: the state taken in Continuous-Time Mode at t1 (after B, before D) with the
 * importer's fixed-step loop; the run to the end (D, the brake, at rest: the PLC latched, the
 * carriage stuck); the state set back: the FMU's time, continuous states, stage and brake are
 * t1's again, and the same loop from t1 gives the same events and end bit for bit (the host's
 * arithmetic is the same and so is every FMU answer). With the external force changed after a
 * Set the run differs; after another Set it is the first again. */
static void test_me_fmu_state(void **state) {
  (void)state;
  const double h = 1e-5;
  const double t1 = imp_between_b_and_d(&ref.run, 1e-3) * 1e-3;
  imp_me s;
  me_new(&s, "me-state", 0);
  long events, resets;
  imp_me_fixed_step(&s, h, t1, &events, &resets);
  const int stage1 = s.ops->stage(&s);
  assert_true(stage1 >= 2 && stage1 < 4); /* slowed down, not braked */
  fmi3FMUState s1 = NULL;
  OK(A.GetFMUState(s.inst, &s1));
  const imp_me at_t1 = s;
  const unsigned vr_t = imp_vr(&fmu, "time"), vr_brake = imp_vr(&fmu, "brake_engaged");
  fmi3Boolean braked;
  imp_me_fixed_step(&s, h, ref.run.t_end, &events, &resets);
  const imp_me first = s;
  OK(A.GetBoolean(s.inst, &vr_brake, 1, &braked, 1));
  assert_true(braked);
  assert_false(isnan(first.t_stage[5]));
  for (int pass = 0; pass < 3; ++pass) {
    OK(A.SetFMUState(s.inst, s1));
    double x[64], t;
    OK(A.GetContinuousStates(s.inst, x, s.n));
    OK(A.GetFloat64(s.inst, &vr_t, 1, &t, 1));
    OK(A.GetBoolean(s.inst, &vr_brake, 1, &braked, 1));
    assert_true(t == at_t1.t);
    assert_memory_equal(x, at_t1.x, s.n * sizeof *x);
    assert_int_equal(s.ops->stage(&s), stage1);
    assert_false(braked);
    const imp_logbook kept = s.lb;
    s = at_t1; /* the host's own state at t1 (its time, states, indicators, stage times) */
    s.lb = kept;
    if (pass == 1) { /* 300 N more against the motion: slower, short of the first run's end */
      const unsigned vr_f = imp_vr(&fmu, "F_ext");
      const double f = ref.params.carriage.F_ext + 300.0;
      OK(A.SetFloat64(s.inst, &vr_f, 1, &f, 1));
    }
    imp_me_fixed_step(&s, h, ref.run.t_end, &events, &resets);
    print_message("ME after SetFMUState (%s): D %.6f s, at rest %.6f s, x %.6f m\n",
                  pass == 1 ? "F_ext + 300 N" : "as taken", s.t_stage[4], s.t_stage[5], s.x[0]);
    if (pass == 1) {
      assert_lt(s.x[0] + 1e-3, first.x[0]);
    } else {
      assert_true(s.t_stage[4] == first.t_stage[4] && s.t_stage[5] == first.t_stage[5]);
      assert_memory_equal(s.x, first.x, s.n * sizeof *s.x);
    }
  }
  OK(A.FreeFMUState(s.inst, &s1));
  OK(A.FreeFMUState(s.inst, &s1)); /* NULL now: ignored */
  A.FreeInstance(s.inst);
  assert_int_equal(s.lb.errors, 0);
}

/* Misuse of FMU states: NULL, a freed state, another instance's, a pointer that is no state,
 * serializing (not provided) -> fmi3Error, logged, no crash and the instance unchanged; Free of
 * NULL ignored; a state reused by Get (overwritten in place); a state set after Terminate
 * resumes; states not freed are freed with the instance (LeakSanitizer would see them
 * otherwise). */
static void test_fmu_state_misuse(void **state) {
  (void)state;
  imp_logbook la = {0}, lb = {0};
  imp_cs_run r;
  fmi3Instance a = cs_start(&la, "a", &r), b = cs_start(&lb, "b", &r);
  fmi3FMUState s = NULL, kept = NULL, stale;
  int not_a_state = 0;
  fmi3FMUState bogus = &not_a_state;
  MISUSE(la, A.GetFMUState(a, NULL), "GetFMUState into NULL");
  MISUSE(la, A.SetFMUState(a, NULL), "SetFMUState of NULL");
  MISUSE(la, A.GetFMUState(a, &bogus), "GetFMUState into a pointer that is no state");
  MISUSE(la, A.SetFMUState(a, bogus), "SetFMUState of a pointer that is no state");
  OK(A.GetFMUState(a, &s));
  stale = s;
  OK(A.GetFMUState(a, &s)); /* into the same copy */
  assert_ptr_equal(s, stale);
  OK(A.GetFMUState(a, &kept)); /* left for FreeInstance */
  MISUSE(lb, A.SetFMUState(b, s), "SetFMUState of another instance's state");
  OK(A.FreeFMUState(a, &s));
  assert_null(s);
  MISUSE(la, A.SetFMUState(a, stale), "SetFMUState of a freed state");
  MISUSE(la, A.FreeFMUState(a, &stale), "FreeFMUState of a freed state");
  OK(A.FreeFMUState(a, &s)); /* *FMUState NULL: ignored */
  OK(A.FreeFMUState(a, NULL));
  size_t size;
  MISUSE(la, A.SerializedFMUStateSize(a, kept, &size), "SerializedFMUStateSize");
  cs_step(a, 0, 1e-3, &r, 0); /* the instance still works, at its time */
  OK(A.Terminate(a));
  OK(A.SetFMUState(a, kept)); /* from Terminated back into Step Mode at t = 0 */
  cs_step(a, 0, 1e-3, &r, 0);
  A.FreeInstance(a);
  A.FreeInstance(b);
  assert_int_equal(la.errors, 7);
  assert_int_equal(lb.errors, 1);
}

/* body(config) run on the FMU of another example, exported and loaded into the globals fmu, A
 * and ref; the paper FMU of the other tests put aside meanwhile and back afterwards. */
static void in_example(const char *config, void (*body)(const char *config)) {
  static imp_fmu paper;
  const api paper_api = A;
  const imp_ref paper_ref = ref;
  paper = fmu;
  assert_int_equal(imp_setup(&fmu, &A.so, &ref, config, "", 3, fmi3_syms,
                             sizeof fmi3_syms / sizeof *fmi3_syms), 0);
  body(config);
  imp_teardown(&fmu, A.so, &ref);
  fmu = paper;
  A = paper_api;
  ref = paper_ref;
}

/* ---- directional derivatives ------------------------------------------------------------- */

/* fmi3GetDirectionalDerivative (providesDirectionalDerivatives="true") against central
 * differences of the derivatives, on the program level (paper.json) and the circuit level
 * (paper_circuit.json), at rest, accelerating, sliding after B and braking after D (importer.c,
 * imp_me_directional_check); a known that is no state and an unknown that is no derivative are
 * refused with one message each. */
static void directional_in(const char *config) {
  imp_me s;
  me_new(&s, "me", 0);
  const double at[] = {0.0, 0.05, 0.45, 0.5 * (ref.run.t_cmd[3] + ref.run.t_cmd[4])};
  char how[96];
  snprintf(how, sizeof how, "FMI 3 %s", config);
  for (int k = 0; k < 4; ++k) {
    long events, resets;
    imp_me_fixed_step(&s, 1e-5, at[k], &events, &resets);
    imp_me_directional_check(&s, &fmu, how);
  }
  const unsigned x = imp_vr(&fmu, "x"), dx = imp_vr(&fmu, "der(x)"), out = imp_vr(&fmu, "x_m");
  double one = 1, r;
  MISUSE(s.lb, A.GetDirectionalDerivative(s.inst, &dx, 1, &out, 1, &one, 1, &r, 1),
         "fmi3GetDirectionalDerivative with respect to an output");
  MISUSE(s.lb, A.GetDirectionalDerivative(s.inst, &out, 1, &x, 1, &one, 1, &r, 1),
         "fmi3GetDirectionalDerivative of an output");
  s.lb.errors -= 2;
  OK(A.Terminate(s.inst));
  A.FreeInstance(s.inst);
  assert_int_equal(s.lb.errors, 0);
}

static void test_directional(void **state) {
  (void)state;
  directional_in("paper.json");
  in_example("paper_circuit.json", directional_in);
}

/* ---- the physical domain ------------------------------------------------------------------ */

/* Bad start values and a state outside the physical domain (issue 22): F_ext = 1e6 N (outside
 * the table's [-1e5, 1e5] N, the description's min/max), 1e308 and -1e6 are refused by
 * SetFloat64 with one message each, as `pneudrive run` refuses them; F_ext = 1e5 N, inside the
 * range, presses the carriage resting on the low stop through it by more than the dead length:
 * EnterInitializationMode returns fmi3Error with one message (x = -0.2 m, below -x01);
 * F_ext = -1e5 N pulls it across the stroke into the high stop, compressing chamber 2 beyond
 * 100 x the supply: the DoStep (CS) or derivative evaluation (ME, under the host's CVODE)
 * where a state leaves the domain returns fmi3Error with one message naming the state and the
 * bound, and x is never reported beyond the stop (the old FMU integrated on, to x = -2 m with
 * 1e6 N). */
static void test_domain(void **state) {
  (void)state;
  const unsigned vr_f = imp_vr(&fmu, "F_ext"), vr_x = imp_vr(&fmu, "x_m");
  imp_logbook lb = {0};
  fmi3Instance c = cs_new(&lb, "cs");
  const double huge[] = {1e6, 1e308, -1e6}, press = 1e5, pull = -1e5;
  for (int i = 0; i < 3; ++i)
    MISUSE(lb, A.SetFloat64(c, &vr_f, 1, &huge[i], 1), "fmi3SetFloat64 of F_ext out of range");
  print_message("F_ext = -1e6 N: %s\n", lb.last);
  OK(A.SetFloat64(c, &vr_f, 1, &press, 1));
  MISUSE(lb, A.EnterInitializationMode(c, fmi3False, 0.0, 0.0, fmi3True, ref.run.t_end),
         "fmi3EnterInitializationMode with the carriage pressed through the stop");
  print_message("F_ext = 1e5 N: %s\n", lb.last);
  A.FreeInstance(c);
  lb.errors = 0;
  c = cs_new(&lb, "cs");
  OK(A.SetFloat64(c, &vr_f, 1, &pull, 1));
  cs_init(c);
  const double h = 1e-3, x_high = ref.params.cylinder.stroke + ref.params.cylinder.x02;
  double x = 0, t = 0;
  int st = fmi3OK;
  for (int k = 0; k < 2000 && st == fmi3OK; ++k) {
    fmi3Boolean ev, term, early;
    fmi3Float64 last;
    st = A.DoStep(c, k * h, h, fmi3True, &ev, &term, &early, &last);
    if (st == fmi3OK) {
      OK(A.GetFloat64(c, &vr_x, 1, &x, 1));
      assert_true(x <= x_high);
      t = (k + 1) * h;
    }
  }
  print_message("CS, F_ext = -1e5 N: DoStep status %d after t = %.3f s (x = %.6f m, bound %.6f "
                "m), %d error(s): %s\n", st, t, x, x_high, lb.errors, lb.last);
  assert_int_equal(st, fmi3Error);
  assert_int_equal(lb.errors, 1);
  assert_non_null(strstr(lb.last, "outside the physical domain"));
  A.FreeInstance(c);
  /* Model Exchange: the host's CVODE stops at the FMU's error */
  imp_me s;
  imp_me_init(&s, &me_ops, &fmu);
  s.inst = A.InstantiateModelExchange("me", fmu.token, fmu.resources, fmi3False, fmi3False, &s.lb,
                                      logger);
  assert_non_null(s.inst);
  OK(A.GetNumberOfContinuousStates(s.inst, &s.n));
  OK(A.GetNumberOfEventIndicators(s.inst, &s.ng));
  OK(A.SetFloat64(s.inst, &vr_f, 1, &pull, 1));
  OK(A.EnterInitializationMode(s.inst, fmi3False, 0.0, 0.0, fmi3False, 0.0));
  OK(A.ExitInitializationMode(s.inst));
  imp_me_begin(&s);
  long events, reinits;
  const int rc = imp_me_cvode_host(&s, 2.0, 1e-3, fmu.tolerance, 0, &events, &reinits);
  print_message("ME, F_ext = -1e5 N: the host stopped at t = %.6f s (x = %.6f m), %d error(s): "
                "%s\n", s.t, s.x[0], s.lb.errors, s.lb.last);
  assert_int_equal(rc, -1);
  assert_true(s.x[0] <= x_high);
  assert_int_equal(s.lb.errors, 1);
  assert_non_null(strstr(s.lb.last, "outside the physical domain"));
  A.FreeInstance(s.inst);
}

/* ---- every example, as a third-party importer runs it ------------------------------------- */

/* Every example's FMU through the hosts of fmusim and FMPy (imp_me_cvode_host, at the
 * description's tolerance): Model Exchange with CVODE's root finder over the indicators,
 * re-initialised only when the FMU says so, outputs every 0.1 ms, and re-initialised after every
 * event, outputs every 1 ms; and Co-Simulation at 1 ms. Each: the final position within
 * 1e-4 m of pneu_sim_run and the command times within one 1 ms step (imp_example_check). The
 * paper FMU of the other tests is put aside meanwhile (the globals fmu, A, ref). */
static void every_example_in(const char *config) {
  for (int k = 0; k < IMP_HOST_RUNS; ++k) {
    const struct imp_host_run *hr = &imp_host_runs[k];
    imp_me s;
    me_new(&s, "me", 0);
    imp_me_host_check(&s, &fmu, &ref.run, hr->reset_always, hr->dt_out, hr->tol_x, hr->tol_t,
                      "FMI 3", config);
    OK(A.Terminate(s.inst));
    A.FreeInstance(s.inst);
    assert_int_equal(s.lb.errors, 0);
  }
  imp_me s;
  me_new(&s, "me", 0);
  imp_me_fixed_check(&s, &ref.run, "FMI 3", config);
  OK(A.Terminate(s.inst));
  A.FreeInstance(s.inst);
  assert_int_equal(s.lb.errors, 0);
  imp_logbook lb = {0};
  imp_cs_run r;
  fmi3Instance c = cs_start(&lb, "cs", &r);
  const double h = 1e-3;
  cs_run_to_end(c, h, &r);
  imp_cs_example_check(&r, &ref, h, "FMI 3", config);
  A.FreeInstance(c);
  assert_int_equal(lb.errors, 0);
}

static void test_every_example(void **state) {
  (void)state;
  for (size_t e = 0; e < IMP_EXAMPLES; ++e) in_example(imp_examples[e], every_example_in);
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
      cmocka_unit_test(test_cs_fmu_state), cmocka_unit_test(test_me_fmu_state),
      cmocka_unit_test(test_fmu_state_misuse), cmocka_unit_test(test_every_example),
      cmocka_unit_test(test_domain), cmocka_unit_test(test_directional),
      cmocka_unit_test(test_instance_parameters),
  };
  return cmocka_run_group_tests(tests, setup, teardown);
}
