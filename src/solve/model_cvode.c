/*
 * CVODE over the model-exchange API (solve/model_cvode.h): the co-simulation FMU's doStep.
 * Every switch is an event indicator of the model, located by CVODE's root finder; at a root
 * the model's event update applies it (modes, projections) and CVODE restarts there, as in
 * pneu_sim_run. A stop time at the communication point keeps CVODE from stepping past it, so
 * the inputs set for the next step act from the right instant.
 */
#include "solve/model_cvode.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#define MAX_EVENTS_PER_ADVANCE 1000

struct pneu_model_cvode {
  pneu_model *m;
  SUNContext ctx;
  N_Vector y, abstol;
  SUNMatrix A;
  SUNLinearSolver LS;
  void *mem;
  int n, ng;
  double t;
  double *g0; /* the indicators after the last restart */
  char msg[256];
};

static int rhs(sunrealtype t, N_Vector y, N_Vector yd, void *ud) {
  pneu_model_cvode *s = ud;
  return pneu_model_derivatives(s->m, t, N_VGetArrayPointer(y), N_VGetArrayPointer(yd)) ? 1 : 0;
}

static int roots(sunrealtype t, N_Vector y, sunrealtype *g, void *ud) {
  pneu_model_cvode *s = ud;
  pneu_model_indicators(s->m, t, N_VGetArrayPointer(y), g);
  return 0;
}

static void on_error(int code, const char *module, const char *function, char *msg, void *ud) {
  pneu_model_cvode *s = ud;
  (void)code;
  snprintf(s->msg, sizeof s->msg, "%s/%s: %s", module, function, msg);
}

static pneu_status fail(pneu_model_cvode *s, pneu_error *err, const char *what, int flag) {
  char *name = CVodeGetReturnFlagName(flag);
  pneu_error_set(err, PNEU_ESOLVER, "CVODE failed at t = %.9g s: %s: %s%s%s", s->t, what,
                 name ? name : "?", s->msg[0] ? ": " : "", s->msg);
  free(name);
  for (char *c = err ? err->message : NULL; c && *c; ++c)
    if ((unsigned char)*c < 0x20) *c = ' ';
  return PNEU_ESOLVER;
}

void pneu_model_cvode_destroy(pneu_model_cvode *s) {
  if (!s) return;
  if (s->mem) CVodeFree(&s->mem);
  if (s->LS) (void)SUNLinSolFree(s->LS); /* nothing to do about a failure while freeing */
  if (s->A) SUNMatDestroy(s->A);
  if (s->y) N_VDestroy(s->y);
  if (s->abstol) N_VDestroy(s->abstol);
  if (s->ctx) (void)SUNContext_Free(&s->ctx);
  free(s->g0);
  free(s);
}

pneu_status pneu_model_cvode_create(pneu_model_cvode **out, pneu_model *m, double rtol,
                                    double atol, double max_step, pneu_error *err) {
  *out = NULL;
  pneu_model_cvode *s = calloc(1, sizeof *s);
  if (!s) return pneu_error_set(err, PNEU_ENOMEM, "out of memory");
  s->m = m;
  s->n = pneu_model_state_count(m);
  s->ng = pneu_model_indicator_count(m);
  s->g0 = calloc((size_t)s->ng + 1, sizeof *s->g0);
  int rc = 0;
  if (!s->g0 || SUNContext_Create(NULL, &s->ctx) < 0 || !(s->y = N_VNew_Serial(s->n, s->ctx)) ||
      !(s->abstol = N_VNew_Serial(s->n, s->ctx)) || !(s->mem = CVodeCreate(CV_BDF, s->ctx)) ||
      !(s->A = SUNDenseMatrix(s->n, s->n, s->ctx)) ||
      !(s->LS = SUNLinSol_Dense(s->y, s->A, s->ctx))) {
    pneu_model_cvode_destroy(s);
    return pneu_error_set(err, PNEU_ENOMEM, "out of memory (CVODE)");
  }
  double *a = N_VGetArrayPointer(s->abstol);
  for (int i = 0; i < s->n; ++i) a[i] = atol * pneu_model_state_nominal(m, i);
  N_VConst(0.0, s->y);
  if ((rc = CVodeSetErrHandlerFn(s->mem, on_error, s)) < 0 ||
      (rc = CVodeInit(s->mem, rhs, 0.0, s->y)) < 0 || (rc = CVodeSetUserData(s->mem, s)) < 0 ||
      (rc = CVodeSVtolerances(s->mem, rtol, s->abstol)) < 0 ||
      (rc = CVodeSetLinearSolver(s->mem, s->LS, s->A)) < 0 ||
      (rc = CVodeRootInit(s->mem, s->ng, roots)) < 0 ||
      (rc = CVodeSetMaxNumSteps(s->mem, 200000L)) < 0 ||
      (rc = CVodeSetNoInactiveRootWarn(s->mem)) < 0 ||
      (max_step > 0 && (rc = CVodeSetMaxStep(s->mem, max_step)) < 0)) {
    pneu_status st = fail(s, err, "setup", rc);
    pneu_model_cvode_destroy(s);
    return st;
  }
  *out = s;
  return PNEU_OK;
}

pneu_status pneu_model_cvode_restart(pneu_model_cvode *s, double t, const double *y,
                                     pneu_error *err) {
  memcpy(N_VGetArrayPointer(s->y), y, sizeof(double) * (size_t)s->n);
  s->t = t;
  pneu_model_indicators(s->m, t, y, s->g0);
  const int rc = CVodeReInit(s->mem, t, s->y);
  return rc < 0 ? fail(s, err, "restart", rc) : PNEU_OK;
}

pneu_status pneu_model_cvode_advance(pneu_model_cvode *s, double t_to, double *y, int *events,
                                     pneu_error *err) {
  double *yy = N_VGetArrayPointer(s->y);
  int nev = 0, rc;
  s->msg[0] = '\0';
  if (events) *events = 0;
  if ((rc = CVodeSetStopTime(s->mem, t_to)) < 0) return fail(s, err, "stop time", rc);
  while (s->t < t_to) {
    double t = s->t;
    const int flag = CVode(s->mem, t_to, s->y, &t, CV_NORMAL);
    if (flag < 0) return fail(s, err, "step", flag);
    s->t = t;
    if (flag != CV_ROOT_RETURN) {
      if (flag == CV_TSTOP_RETURN || t >= t_to) break;
      continue;
    }
    int changed = 0;
    (void)pneu_model_event_update(s->m, t, yy, s->g0, &changed, NULL, 0);
    if (++nev > MAX_EVENTS_PER_ADVANCE)
      return pneu_error_set(err, PNEU_ESOLVER,
                            "event chattering: %d events before t = %.9g s", nev, t);
    pneu_status st = pneu_model_cvode_restart(s, t, yy, err);
    if (st) return st;
    if ((rc = CVodeSetStopTime(s->mem, t_to)) < 0) return fail(s, err, "stop time", rc);
  }
  s->t = t_to;
  memcpy(y, yy, sizeof(double) * (size_t)s->n);
  if (events) *events = nev;
  return PNEU_OK;
}
