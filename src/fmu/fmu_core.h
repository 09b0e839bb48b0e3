/*
 * What the FMI 3.0 and 2.0 wrappers (fmi3_functions.c, fmi2_functions.c) share: one FMU
 * instance over the model-exchange API (include/pneudrive/model.h), its state machine, the
 * variables by value reference, the logger and co-simulation's doStep (solve/model_cvode.h).
 * Everything lives in the instance: no globals, so instances are independent.
 */
#ifndef PNEU_FMU_CORE_H
#define PNEU_FMU_CORE_H

#include <stddef.h>

#include "pneudrive/model.h"
#include "solve/model_cvode.h"

/** Interface of an instance. */
typedef enum fmu_kind { FMU_ME = 1, FMU_CS = 2 } fmu_kind;

/** The states of the FMI state machines (FMI 2.0's names map onto them). */
typedef enum fmu_state {
  FMU_INSTANTIATED = 1u << 0,
  FMU_INIT = 1u << 1,
  FMU_EVENT = 1u << 2,
  FMU_CONT = 1u << 3,
  FMU_STEP = 1u << 4,
  FMU_TERMINATED = 1u << 5,
  FMU_ERROR = 1u << 6
} fmu_state;

/** Status codes, the same numbers in FMI 2.0 and 3.0. */
enum { FMU_OK = 0, FMU_WARNING = 1, FMU_DISCARD = 2, FMU_ERR = 3, FMU_FATAL = 4 };

/** The importer's logger, adapted by each wrapper. */
typedef void (*fmu_log_fn)(void *inst, int status, const char *category, const char *message);

/** A copy of an instance's state (FMI's FMUState), owned by the instance (fmu_core.c). */
typedef struct fmu_snapshot fmu_snapshot;

typedef struct fmu_inst {
  char name[128];
  fmu_kind kind;
  fmu_state state;
  int fmi_version; /* 2 or 3, for messages */
  int logging;     /* loggingOn: events and calls are logged (errors always are) */
  int log_events;
  fmu_log_fn log;  /* the wrapper's adapter to the importer's callback */
  void *env;       /* for the adapter */
  void *cb;        /* the importer's callback (struct or function), for the adapter */
  pneu_params loaded;  /* as read from resources/ */
  pneu_params pending; /* with the parameters set since */
  int params_dirty, inputs_dirty, external;
  pneu_model *m;
  pneu_model_cvode *cs;
  int n, ng;
  double t;
  double *y, *g_prev, *scratch;
  double tol;     /* the importer's tolerance (CS), 0: the parameters' */
  long events;    /* event updates done */
  fmu_snapshot *snapshots; /* the FMU states taken and not freed (freed with the instance) */
} fmu_inst;

/** Create an instance: read resource_dir/params.json, check the token. NULL on failure
 * (logged through log, which may be NULL). */
fmu_inst *fmu_instantiate(fmu_kind kind, const char *name, const char *token,
                          const char *resource_dir, int logging, int fmi_version,
                          fmu_log_fn log, void *env, void *cb);
void fmu_free(fmu_inst *f);

/** Log an error (always) or an event (if logging); returns FMU_ERR for error(). */
int fmu_error(fmu_inst *f, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;
void fmu_logf(fmu_inst *f, const char *category, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

/** 0 if the instance is in one of `allowed` (fmu_state bits), else logs and returns FMU_ERR. */
int fmu_check(fmu_inst *f, unsigned allowed, const char *fn);

int fmu_enter_init(fmu_inst *f, double start_time, int tol_defined, double tol);
int fmu_exit_init(fmu_inst *f);
int fmu_terminate(fmu_inst *f);
int fmu_reset(fmu_inst *f);

/** Get and set by value reference. type: pneu_var_type the caller's function serves. */
int fmu_get(fmu_inst *f, const unsigned *vr, size_t nvr, double *values, pneu_var_type type,
            const char *fn);
int fmu_set(fmu_inst *f, const unsigned *vr, size_t nvr, const double *values,
            pneu_var_type type, const char *fn);

/** The range a variable's values must keep: a parameter's entry (pneu_model_var_param), the
 * input F_ext's (carriage.F_ext's); NULL for the others (the description's min and max). */
const pneu_param_info *fmu_range_of(const pneu_model *m, const pneu_model_var *v);

/* Model exchange */
/** Directional derivatives (FMI 3.0 section 2.2.11, FMI 2.0 section 2.1.9) of the state
 * derivatives (unknowns: der(...) value references) with respect to the continuous states
 * (knowns), from the analytic Jacobian at the instance's (t, y), the modes held fixed:
 * sens[i] = sum_j d der(unknown i) / d known j * seed[j]. Model Exchange only. */
int fmu_directional(fmu_inst *f, const unsigned *unknowns, size_t nu, const unsigned *knowns,
                    size_t nk, const double *seed, double *sens, const char *fn);
int fmu_update_discrete(fmu_inst *f, int *values_changed);
int fmu_set_time(fmu_inst *f, double t);
int fmu_set_states(fmu_inst *f, const double *x, size_t n);
int fmu_get_states(fmu_inst *f, double *x, size_t n);
int fmu_get_derivatives(fmu_inst *f, double *dx, size_t n);
int fmu_get_indicators(fmu_inst *f, double *g, size_t n);
int fmu_get_nominals(fmu_inst *f, double *x, size_t n);

/* FMU states (FMI 3.0 2.2.6.4, FMI 2.0 2.1.8): Get copies the instance's state into *state (a
 * new copy if *state is NULL, else into the copy *state, which must be one of this instance's);
 * Set puts a copy back (any number of times; also after an error); Free releases *state and sets
 * it to NULL (NULL or *state NULL: nothing to do). A pointer that is not one of this instance's
 * live copies is refused with FMU_ERR, never dereferenced. */
int fmu_get_fmu_state(fmu_inst *f, void **state, const char *fn);
int fmu_set_fmu_state(fmu_inst *f, const void *state, const char *fn);
int fmu_free_fmu_state(fmu_inst *f, void **state, const char *fn);

/* Co-simulation */
int fmu_do_step(fmu_inst *f, double t, double h);

#endif
