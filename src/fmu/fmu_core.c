/*
 * One FMU instance over the model-exchange API, shared by the FMI 3.0 and 2.0 wrappers (see
 * fmu_core.h). The rules of the standards on what may be called when are checked here with
 * one mask of allowed states per function; a misuse (an unknown value reference, a set of a
 * constant or an output, a call in the wrong state, a NULL argument, a wrong array size) is
 * answered with FMU_ERR and a message through the importer's logger, never with a crash, and
 * leaves the instance as it was.
 *
 * Parameters set before or during initialization are applied when they are needed (a get in
 * Initialization Mode, its end); tunable ones set in Event Mode (ME) or between steps (CS) at
 * the next event update or doStep. The parameter file is resources/params.json, SI numbers
 * only (written by `pneudrive fmu`), so no unit database is read at run time.
 */
#include "fmu/fmu_core.h"

#include <float.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "circuit/model_jacobian.h"
#include "pneudrive/io.h"

/* The event indicators' hysteresis (settle_signs). */
#define FMU_Z_HYSTERESIS (4.0 * DBL_EPSILON)

static void vlog(fmu_inst *f, int status, const char *category, const char *fmt, va_list ap) {
  if (!f || !f->log) return;
  char msg[1024];
  vsnprintf(msg, sizeof msg, fmt, ap);
  f->log(f, status, category, msg);
}

int fmu_error(fmu_inst *f, const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  vlog(f, FMU_ERR, "logStatusError", fmt, ap);
  va_end(ap);
  return FMU_ERR;
}

void fmu_logf(fmu_inst *f, const char *category, const char *fmt, ...) {
  if (!f || !f->logging) return;
  if (strcmp(category, "logEvents") == 0 && !f->log_events) return;
  va_list ap;
  va_start(ap, fmt);
  vlog(f, FMU_OK, category, fmt, ap);
  va_end(ap);
}

static const char *state_name(fmu_state s) {
  switch (s) {
    case FMU_INSTANTIATED: return "Instantiated";
    case FMU_INIT: return "Initialization Mode";
    case FMU_EVENT: return "Event Mode";
    case FMU_CONT: return "Continuous-Time Mode";
    case FMU_STEP: return "Step Mode";
    case FMU_TERMINATED: return "Terminated";
    case FMU_ERROR: return "an error state";
  }
  return "?";
}

int fmu_check(fmu_inst *f, unsigned allowed, const char *fn) {
  if (!f) return FMU_ERR; /* no instance: nothing to log through */
  if (f->state & allowed) return FMU_OK;
  return fmu_error(f, "%s: not allowed in %s", fn, state_name(f->state));
}

/* The instantiation token: FNV-1a (64 bits) of resources/params.json, as `pneudrive fmu`
 * writes it into modelDescription.xml. */
static int file_token(const char *path, char *token, size_t size) {
  FILE *fp = fopen(path, "rb");
  if (!fp) return -1;
  unsigned long long h = 1469598103934665603ull;
  unsigned char buf[4096];
  size_t k;
  while ((k = fread(buf, 1, sizeof buf, fp)) > 0)
    for (size_t i = 0; i < k; ++i) h = (h ^ buf[i]) * 1099511628211ull;
  const int bad = ferror(fp);
  fclose(fp);
  if (bad) return -1;
  snprintf(token, size, "{pneudrive-%016llx}", h);
  return 0;
}

static int alloc_arrays(fmu_inst *f) {
  f->n = pneu_model_state_count(f->m);
  f->ng = pneu_model_indicator_count(f->m);
  const size_t big = (size_t)(2 * f->n + f->ng + PNEU_COL_MAX) + 1;
  free(f->y);
  free(f->g_prev);
  free(f->scratch);
  f->y = calloc((size_t)f->n + 1, sizeof *f->y);
  f->g_prev = calloc((size_t)f->ng + 1, sizeof *f->g_prev);
  f->scratch = calloc(big, sizeof *f->scratch);
  return f->y && f->g_prev && f->scratch ? 0 : -1;
}

fmu_inst *fmu_instantiate(fmu_kind kind, const char *name, const char *token,
                          const char *resource_dir, int logging, int fmi_version,
                          fmu_log_fn log, void *env, void *cb) {
  fmu_inst *f = calloc(1, sizeof *f);
  if (!f) return NULL;
  f->kind = kind;
  f->fmi_version = fmi_version;
  f->logging = logging;
  f->log_events = logging;
  f->log = log;
  f->env = env;
  f->cb = cb;
  snprintf(f->name, sizeof f->name, "%s", name && *name ? name : "pneudrive");
  f->state = FMU_INSTANTIATED;
  if (!name || !*name) {
    fmu_error(f, "instantiate: the instance name is empty");
    free(f);
    return NULL;
  }
  if (!resource_dir || !*resource_dir) {
    fmu_error(f, "instantiate: no resource location: the parameters are in the FMU's "
                 "resources/params.json");
    free(f);
    return NULL;
  }
  char path[4096], tok[64];
  const size_t len = strlen(resource_dir);
  snprintf(path, sizeof path, "%s%sparams.json", resource_dir,
           resource_dir[len - 1] == '/' ? "" : "/");
  if (file_token(path, tok, sizeof tok) != 0) {
    fmu_error(f, "instantiate: cannot read %s", path);
    free(f);
    return NULL;
  }
  if (!token || strcmp(token, tok) != 0) {
    fmu_error(f, "instantiate: the instantiation token %s does not match the resources (%s): "
                 "modelDescription.xml and resources/params.json come from different exports",
              token ? token : "(none)", tok);
    free(f);
    return NULL;
  }
  pneu_error err;
  pneu_params_default(&f->loaded);
  if (pneu_params_load_file(&f->loaded, path, &err) != PNEU_OK ||
      pneu_model_create(&f->m, &f->loaded, &err) != PNEU_OK) {
    fmu_error(f, "instantiate: %s", err.message);
    free(f);
    return NULL;
  }
  f->pending = f->loaded;
  if (alloc_arrays(f) != 0) {
    fmu_error(f, "instantiate: out of memory");
    fmu_free(f);
    return NULL;
  }
  fmu_logf(f, "logCalls", "instantiated (%s, %d states, %d event indicators)",
           kind == FMU_ME ? "Model Exchange" : "Co-Simulation", f->n, f->ng);
  return f;
}

void fmu_free(fmu_inst *f) {
  if (!f) return;
  while (f->snapshots) {
    void *s = f->snapshots;
    (void)fmu_free_fmu_state(f, &s, "FreeInstance");
  }
  pneu_model_cvode_destroy(f->cs);
  pneu_model_destroy(f->m);
  free(f->y);
  free(f->g_prev);
  free(f->scratch);
  free(f);
}

/* Apply pending parameters to the model (keeping its modes). */
static int apply_params(fmu_inst *f) {
  if (!f->params_dirty) return FMU_OK;
  pneu_error err;
  if (pneu_model_set_params(f->m, &f->pending, &err) != PNEU_OK) {
    f->pending = *pneu_model_params(f->m);
    f->params_dirty = 0;
    return fmu_error(f, "parameters refused, the previous ones kept: %s", err.message);
  }
  f->params_dirty = 0;
  return FMU_OK;
}

/* The indicators' signs after an event update (or the initial state), into f->g_prev: those of
 * the model's indicators g where g != 0; where g is exactly 0 (the new mode's v = 0 after a
 * breakaway, a position reset onto a stop) the sign g takes next along the motion (g at
 * (t + h, y + h y') for h = 1 µs), +1 if it stays 0 (a stuck body's v), stored as that sign
 * times FMU_Z_HYSTERESIS. GetEventIndicators reports z = g + sign(g_prev) FMU_Z_HYSTERESIS,
 * so no z is exactly 0 after an event (FMI 3.0 section 3.1; an importer's root finder, such as
 * CVODE's without a restart, refuses a root that stays at 0), and the event update compares g
 * with the same signs, so that the importer's crossing of z and the model's crossing of g are
 * one and the same. The hysteresis is 4 ULPs of 1 in the indicator's SI unit (8.9e-16 m, m/s,
 * N or Pa): far below every tolerance, so the results are those without it. */
static void settle_signs(fmu_inst *f) {
  pneu_model_indicators(f->m, f->t, f->y, f->g_prev);
  int zero = 0;
  for (int i = 0; i < f->ng; ++i) zero |= f->g_prev[i] == 0.0;
  if (!zero) return;
  const double h = 1e-6;
  double *yd = f->scratch, *y1 = f->scratch + f->n, *g1 = f->scratch + 2 * f->n;
  if (pneu_model_derivatives(f->m, f->t, f->y, yd) != PNEU_OK)
    memset(yd, 0, (size_t)f->n * sizeof *yd);
  for (int i = 0; i < f->n; ++i) y1[i] = f->y[i] + h * yd[i];
  pneu_model_indicators(f->m, f->t + h, y1, g1);
  for (int i = 0; i < f->ng; ++i)
    if (f->g_prev[i] == 0.0) f->g_prev[i] = g1[i] < 0 ? -FMU_Z_HYSTERESIS : FMU_Z_HYSTERESIS;
}

static int check_domain(fmu_inst *f, const char *fn);

/* In Initialization Mode: the initial state from the parameters and inputs set so far. */
static int init_state(fmu_inst *f) {
  int st = apply_params(f);
  if (st) return st;
  pneu_model_set_external(f->m, f->external);
  pneu_model_initial(f->m, f->y);
  settle_signs(f);
  f->inputs_dirty = 0;
  return check_domain(f, "the initial state");
}

int fmu_enter_init(fmu_inst *f, double start_time, int tol_defined, double tol) {
  int st = fmu_check(f, FMU_INSTANTIATED, "EnterInitializationMode");
  if (st) return st;
  if (!isfinite(start_time)) return fmu_error(f, "EnterInitializationMode: start time is not finite");
  if (tol_defined && !(tol > 0 && tol < 1))
    return fmu_error(f, "EnterInitializationMode: tolerance %g is not in (0, 1)", tol);
  f->t = start_time;
  f->tol = tol_defined ? tol : 0.0;
  f->state = FMU_INIT;
  return init_state(f);
}

/* Co-simulation: the integrator (created if there is none) started at (t, y). */
static int start_integrator(fmu_inst *f, const char *fn) {
  const pneu_params *p = pneu_model_params(f->m);
  pneu_error err;
  if ((!f->cs && pneu_model_cvode_create(&f->cs, f->m, f->tol > 0 ? f->tol : p->sim.rtol,
                                         p->sim.atol, p->sim.max_step, &err) != PNEU_OK) ||
      pneu_model_cvode_restart(f->cs, f->t, f->y, &err) != PNEU_OK)
    return fmu_error(f, "%s: %s", fn, err.message);
  return FMU_OK;
}

int fmu_exit_init(fmu_inst *f) {
  int st = fmu_check(f, FMU_INIT, "ExitInitializationMode");
  if (st) return st;
  if ((st = init_state(f))) return st;
  if (f->kind == FMU_CS) {
    pneu_model_cvode_destroy(f->cs);
    f->cs = NULL;
    if ((st = start_integrator(f, "ExitInitializationMode"))) return st;
    f->state = FMU_STEP;
  } else {
    f->state = FMU_EVENT;
  }
  return FMU_OK;
}

int fmu_terminate(fmu_inst *f) {
  int st = fmu_check(f, FMU_INIT | FMU_EVENT | FMU_CONT | FMU_STEP, "Terminate");
  if (st) return st;
  fmu_logf(f, "logCalls", "terminated at t = %.9g s after %ld event updates", f->t, f->events);
  f->state = FMU_TERMINATED;
  return FMU_OK;
}

int fmu_reset(fmu_inst *f) {
  if (!f) return FMU_ERR;
  pneu_error err;
  pneu_model_cvode_destroy(f->cs);
  f->cs = NULL;
  pneu_model_destroy(f->m);
  f->m = NULL;
  if (pneu_model_create(&f->m, &f->loaded, &err) != PNEU_OK || alloc_arrays(f) != 0) {
    f->state = FMU_ERROR;
    return fmu_error(f, "Reset: %s", f->m ? "out of memory" : err.message);
  }
  f->pending = f->loaded;
  f->params_dirty = f->inputs_dirty = f->external = 0;
  f->t = 0.0;
  f->events = 0;
  f->state = FMU_INSTANTIATED;
  return FMU_OK;
}

static const char *type_name(pneu_var_type t) {
  return t == PNEU_VAR_FLOAT64 ? "Float64" : t == PNEU_VAR_INT32 ? "Int32" : "Boolean";
}

/* The variable of vr if it exists and has the type asked for; else logs and returns NULL. */
static const pneu_model_var *lookup(fmu_inst *f, unsigned vr, pneu_var_type type, const char *fn) {
  const pneu_model_var *v = pneu_model_var_find(f->m, vr);
  if (!v) {
    fmu_error(f, "%s: unknown value reference %u", fn, vr);
    return NULL;
  }
  if (v->type != type) {
    fmu_error(f, "%s: %s (value reference %u) is a %s variable", fn, v->name, vr,
              type_name(v->type));
    return NULL;
  }
  return v;
}

static double param_value(const pneu_params *p, const pneu_param_info *in) {
  const void *fld = (const char *)p + in->offset;
  return in->kind == PNEU_PARAM_ENUM ? (double)*(const int *)fld : *(const double *)fld;
}

int fmu_get(fmu_inst *f, const unsigned *vr, size_t nvr, double *values, pneu_var_type type,
            const char *fn) {
  int st = fmu_check(f, FMU_INIT | FMU_EVENT | FMU_CONT | FMU_STEP | FMU_TERMINATED, fn);
  if (st) return st;
  if (nvr > 0 && (!vr || !values)) return fmu_error(f, "%s: NULL value references or values", fn);
  if (f->state == FMU_INIT && (f->params_dirty || f->inputs_dirty) && (st = init_state(f)))
    return st;
  const double *row = NULL;
  for (size_t i = 0; i < nvr; ++i) {
    const pneu_model_var *v = lookup(f, vr[i], type, fn);
    if (!v) return FMU_ERR;
    switch (v->kind) {
      case PNEU_VARK_PARAM: values[i] = param_value(&f->pending, pneu_model_var_param(f->m, v)); break;
      case PNEU_VARK_EXTERNAL: values[i] = f->external; break;
      case PNEU_VARK_OUTPUT:
        if (!row) { /* one evaluation for all the outputs of this call */
          pneu_model_outputs(f->m, f->t, f->y, f->scratch);
          row = f->scratch;
        }
        values[i] = row[v->index];
        break;
      default: values[i] = pneu_model_var_value(f->m, v, f->t, f->y); break;
    }
  }
  return FMU_OK;
}

const pneu_param_info *fmu_range_of(const pneu_model *m, const pneu_model_var *v) {
  if (v->kind == PNEU_VARK_PARAM) return pneu_model_var_param(m, v);
  if (v->kind == PNEU_VARK_INPUT && v->index == PNEU_INPUT_F_EXT)
    return pneu_param_find("carriage.F_ext"); /* the input takes the file's value's place */
  return NULL;
}

/* The physical domain of the state, as pneu_sim_run checks it (src/solve/domain.h, docs/model.md
 * "Physical domain"): every state finite, every pressure absolute and 0 < p < 100 p_supply,
 * every temperature T > 0, the carriage -x01 <= x <= stroke + x02 (through an end stop by at
 * most the dead length on that side). FMU_OK inside; else the instance goes to its error state
 * and one error is logged, naming the time, the state, its value and the bound. */
static int check_domain(fmu_inst *f, const char *fn) {
  const pneu_params *p = pneu_model_params(f->m);
  for (int i = 0; i < f->n; ++i) {
    const double y = f->y[i];
    const char *name = pneu_model_state_name(f->m, i), *unit = pneu_model_state_unit(f->m, i);
    const char *why = NULL;
    double limit = 0;
    if (!isfinite(y)) {
      f->state = FMU_ERROR;
      return fmu_error(f, "%s: t = %.9g s: %s = %g %s is not finite: outside the physical domain",
                       fn, f->t, name, y, unit);
    } else if (strcmp(unit, "Pa") == 0 && !(y > 0)) {
      why = "is not above (absolute pressure)";
    } else if (strcmp(unit, "Pa") == 0 && !(y < 100.0 * p->gas.p_supply)) {
      why = "is not below (100 x the supply gas.p_supply)";
      limit = 100.0 * p->gas.p_supply;
    } else if (strcmp(unit, "K") == 0 && !(y > 0)) {
      why = "is not above (absolute temperature)";
    } else if (strcmp(name, "x") == 0 && y < -p->cylinder.x01) {
      why = "is below (the low end stop at 0 m, through it by at most the dead length "
            "cylinder.x01)";
      limit = -p->cylinder.x01;
    } else if (strcmp(name, "x") == 0 && y > p->cylinder.stroke + p->cylinder.x02) {
      why = "is above (the high end stop at cylinder.stroke, through it by at most the dead "
            "length cylinder.x02)";
      limit = p->cylinder.stroke + p->cylinder.x02;
    }
    if (why) {
      f->state = FMU_ERROR;
      return fmu_error(f, "%s: t = %.9g s: %s = %.9g %s %s %.9g %s: outside the physical domain",
                       fn, f->t, name, y, unit, why, limit, unit);
      /* e.g. "DoStep: t = 0.2 s: x = -0.03 m is below (the low end stop ...) -0.025 m: ..." */
    }
  }
  return FMU_OK;
}

/* May v be set now? NULL if yes, else why not. */
static const char *why_not_settable(const fmu_inst *f, const pneu_model_var *v) {
  if (v->variability == PNEU_VARY_CONSTANT) return "it is a constant";
  if (v->causality != PNEU_CAUS_PARAMETER && v->causality != PNEU_CAUS_INPUT)
    return v->causality == PNEU_CAUS_OUTPUT ? "it is an output"
           : v->kind == PNEU_VARK_STATE    ? "it is a continuous state (set it with SetContinuousStates)"
                                            : "it is computed by the model";
  switch (f->state) {
    case FMU_INSTANTIATED:
    case FMU_INIT: return NULL;
    case FMU_EVENT:
    case FMU_STEP:
      if (v->causality == PNEU_CAUS_INPUT || v->variability == PNEU_VARY_TUNABLE) return NULL;
      return "a fixed parameter can be set only before initialization ends";
    case FMU_CONT:
      if (v->causality == PNEU_CAUS_INPUT && v->variability == PNEU_VARY_CONTINUOUS) return NULL;
      return "only continuous inputs can be set in Continuous-Time Mode";
    default: return "not in this state";
  }
}

int fmu_set(fmu_inst *f, const unsigned *vr, size_t nvr, const double *values,
            pneu_var_type type, const char *fn) {
  int st = fmu_check(f, FMU_INSTANTIATED | FMU_INIT | FMU_EVENT | FMU_CONT | FMU_STEP, fn);
  if (st) return st;
  if (nvr > 0 && (!vr || !values)) return fmu_error(f, "%s: NULL value references or values", fn);
  for (size_t i = 0; i < nvr; ++i) { /* all checked before any is set */
    const pneu_model_var *v = lookup(f, vr[i], type, fn);
    if (!v) return FMU_ERR;
    const char *why = why_not_settable(f, v);
    if (why) return fmu_error(f, "%s: cannot set %s (value reference %u) in %s: %s", fn, v->name,
                              vr[i], state_name(f->state), why);
    if (!isfinite(values[i]))
      return fmu_error(f, "%s: %s: %g is not a finite number", fn, v->name, values[i]);
    const pneu_param_info *in = fmu_range_of(f->m, v);
    if (in && !pneu_param_in_range(in, values[i])) {
      char range[128];
      pneu_param_range_text(in, range, sizeof range);
      return fmu_error(f, "%s: %s: %g is out of range %s", fn, v->name, values[i], range);
    }
  }
  for (size_t i = 0; i < nvr; ++i) {
    const pneu_model_var *v = pneu_model_var_find(f->m, vr[i]);
    switch (v->kind) {
      case PNEU_VARK_PARAM:
        *(double *)pneu_param_ptr(&f->pending, pneu_model_var_param(f->m, v)) = values[i];
        f->params_dirty = 1;
        break;
      case PNEU_VARK_EXTERNAL:
        f->external = values[i] != 0.0;
        f->inputs_dirty = 1;
        break;
      case PNEU_VARK_INPUT:
        (void)pneu_model_set_input(f->m, (pneu_model_input)v->index, values[i]);
        /* a force in Continuous-Time Mode acts in the derivatives at once; everything else at
         * the next event update, doStep (a restart) or initial state */
        if (!(v->index == PNEU_INPUT_F_EXT && f->state == FMU_CONT)) f->inputs_dirty = 1;
        break;
      default: break;
    }
  }
  return FMU_OK;
}

int fmu_update_discrete(fmu_inst *f, int *values_changed) {
  int st = fmu_check(f, FMU_EVENT, "UpdateDiscreteStates");
  if (st || (st = check_domain(f, "UpdateDiscreteStates"))) return st;
  *values_changed = 0;
  if ((st = apply_params(f))) return st;
  pneu_event ev[16];
  int changed = 0;
  const int n = pneu_model_event_update(f->m, f->t, f->y, f->g_prev, &changed, ev, 16);
  for (int i = 0; i < n && i < 16; ++i)
    fmu_logf(f, "logEvents", "t = %.9g s: %s (x = %.6g m, v = %.6g m/s)", ev[i].t, ev[i].what,
             ev[i].x, ev[i].v);
  settle_signs(f);
  f->inputs_dirty = 0;
  f->events++;
  /* A mode switch changes the right-hand side discontinuously: an importer that keeps its
   * multistep history across it (CVODE not re-initialised, as fmusim and FMPy <= 0.3.29 do
   * unless told) would go on from a step taken with the old mode's derivatives past the root.
   * So a switch is reported as changed states (their values are the same; the importer reads
   * them back and restarts its integrator there, as pneudrive's own event loop does). */
  *values_changed = changed || n > 0;
  return FMU_OK;
}

int fmu_set_time(fmu_inst *f, double t) {
  int st = fmu_check(f, FMU_EVENT | FMU_CONT, "SetTime");
  if (st) return st;
  if (!isfinite(t)) return fmu_error(f, "SetTime: %g is not a finite time", t);
  f->t = t;
  return FMU_OK;
}

static int check_array(fmu_inst *f, const void *a, size_t n, size_t want, const char *fn) {
  if (!a && want > 0) return fmu_error(f, "%s: NULL array", fn);
  if (n != want) return fmu_error(f, "%s: %zu values given, the model has %zu", fn, n, want);
  return FMU_OK;
}

int fmu_set_states(fmu_inst *f, const double *x, size_t n) {
  int st = fmu_check(f, FMU_EVENT | FMU_CONT, "SetContinuousStates");
  if (st || (st = check_array(f, x, n, (size_t)f->n, "SetContinuousStates"))) return st;
  for (size_t i = 0; i < n; ++i)
    if (!isfinite(x[i]))
      return fmu_error(f, "SetContinuousStates: %s = %g is not finite",
                       pneu_model_state_name(f->m, (int)i), x[i]);
  memcpy(f->y, x, n * sizeof *x);
  return FMU_OK;
}

static int prepare_get(fmu_inst *f, const void *a, size_t n, size_t want, const char *fn) {
  int st = fmu_check(f, FMU_INIT | FMU_EVENT | FMU_CONT | FMU_TERMINATED, fn);
  if (st || (st = check_array(f, a, n, want, fn))) return st;
  if (f->state == FMU_INIT && (f->params_dirty || f->inputs_dirty)) return init_state(f);
  return FMU_OK;
}

int fmu_get_states(fmu_inst *f, double *x, size_t n) {
  int st = prepare_get(f, x, n, (size_t)f->n, "GetContinuousStates");
  if (st) return st;
  memcpy(x, f->y, n * sizeof *x);
  return FMU_OK;
}

int fmu_get_derivatives(fmu_inst *f, double *dx, size_t n) {
  int st = prepare_get(f, dx, n, (size_t)f->n, "GetContinuousStateDerivatives");
  if (st || (st = check_domain(f, "GetContinuousStateDerivatives"))) return st;
  if (pneu_model_derivatives(f->m, f->t, f->y, dx) != PNEU_OK)
    return fmu_error(f, "GetContinuousStateDerivatives: not finite at t = %.9g s", f->t);
  return FMU_OK;
}

/* The state index of a continuous state's value reference (want_state) or of its derivative's;
 * -1 if vr is neither. */
static int state_of(const fmu_inst *f, unsigned vr, int want_state) {
  const pneu_model_var *v = pneu_model_var_find(f->m, vr);
  if (!v) return -1;
  if (want_state) return v->kind == PNEU_VARK_STATE ? v->index : -1;
  return v->kind == PNEU_VARK_DERIVATIVE ? v->index : -1;
}

int fmu_directional(fmu_inst *f, const unsigned *unknowns, size_t nu, const unsigned *knowns,
                    size_t nk, const double *seed, double *sens, const char *fn) {
  int st = fmu_check(f, FMU_INIT | FMU_EVENT | FMU_CONT, fn);
  if (st) return st;
  if (f->kind != FMU_ME) return fmu_error(f, "%s: provided for Model Exchange only", fn);
  if ((nu && (!unknowns || !sens)) || (nk && (!knowns || !seed)))
    return fmu_error(f, "%s: NULL arrays", fn);
  for (size_t i = 0; i < nu; ++i)
    if (state_of(f, unknowns[i], 0) < 0)
      return fmu_error(f, "%s: unknown %u is not the derivative of a continuous state (only "
                          "der(state) with respect to the states are provided)", fn, unknowns[i]);
  for (size_t j = 0; j < nk; ++j)
    if (state_of(f, knowns[j], 1) < 0)
      return fmu_error(f, "%s: known %u is not a continuous state (only der(state) with respect "
                          "to the states are provided)", fn, knowns[j]);
  if (f->state == FMU_INIT && (f->params_dirty || f->inputs_dirty) && (st = init_state(f)))
    return st;
  const size_t n = (size_t)f->n;
  double *J = malloc(n * n * sizeof *J);
  if (!J) return fmu_error(f, "%s: out of memory", fn);
  pneu_model_jacobian(f->m, f->t, f->y, J);
  for (size_t i = 0; i < nu; ++i) {
    const size_t r = (size_t)state_of(f, unknowns[i], 0);
    double s = 0;
    for (size_t j = 0; j < nk; ++j) s += J[r * n + (size_t)state_of(f, knowns[j], 1)] * seed[j];
    sens[i] = s;
  }
  free(J);
  return FMU_OK;
}

int fmu_get_indicators(fmu_inst *f, double *g, size_t n) {
  int st = prepare_get(f, g, n, (size_t)f->ng, "GetEventIndicators");
  if (st) return st;
  pneu_model_indicators(f->m, f->t, f->y, g);
  for (size_t i = 0; i < n; ++i) g[i] += f->g_prev[i] < 0 ? -FMU_Z_HYSTERESIS : FMU_Z_HYSTERESIS;
  return FMU_OK;
}

int fmu_get_nominals(fmu_inst *f, double *x, size_t n) {
  int st = fmu_check(f, FMU_INSTANTIATED | FMU_INIT | FMU_EVENT | FMU_CONT | FMU_TERMINATED,
                     "GetNominalsOfContinuousStates");
  if (st || (st = check_array(f, x, n, (size_t)f->n, "GetNominalsOfContinuousStates"))) return st;
  for (size_t i = 0; i < n; ++i) x[i] = pneu_model_state_nominal(f->m, (int)i);
  return FMU_OK;
}

int fmu_do_step(fmu_inst *f, double t, double h) {
  int st = fmu_check(f, FMU_STEP, "DoStep");
  if (st) return st;
  if (!isfinite(t) || !isfinite(h) || h <= 0)
    return fmu_error(f, "DoStep: communication point %g and step %g: the step must be > 0", t, h);
  if (fabs(t - f->t) > 1e-9 * fmax(1.0, fabs(t)))
    return fmu_error(f, "DoStep: communication point %.12g s is not the FMU's time %.12g s", t,
                     f->t);
  pneu_error err;
  if (f->params_dirty || f->inputs_dirty) { /* inputs or tunable parameters changed */
    if ((st = apply_params(f))) return st;
    int changed = 0;
    (void)pneu_model_event_update(f->m, f->t, f->y, NULL, &changed, NULL, 0);
    f->inputs_dirty = 0;
    if (pneu_model_cvode_restart(f->cs, f->t, f->y, &err) != PNEU_OK) {
      f->state = FMU_ERROR;
      return fmu_error(f, "DoStep: %s", err.message);
    }
  }
  int nev = 0;
  if (pneu_model_cvode_advance(f->cs, f->t + h, f->y, &nev, &err) != PNEU_OK) {
    f->state = FMU_ERROR;
    return fmu_error(f, "DoStep: %s", err.message);
  }
  f->events += nev;
  if (nev) fmu_logf(f, "logEvents", "DoStep to t = %.9g s: %d event(s)", t + h, nev);
  f->t = t + h;
  return check_domain(f, "DoStep");
}

/* ---- FMU states ---------------------------------------------------------------------------- */

/* Everything of an instance that determines its future: the state machine's state, time, the
 * continuous states, the indicators of the last event update (the next update's crossings are
 * found against them), the parameters and inputs set and not yet applied, the tolerance, and
 * the model's own state (parameters, modes with the PLC's latches, inputs: model.h). The
 * integrator of co-simulation is not copied: it is restarted at (t, y) by both Get and Set, so
 * the steps after either are the same computation. */
struct fmu_snapshot {
  fmu_snapshot *next;
  fmu_state state;
  double t, tol;
  long events;
  int params_dirty, inputs_dirty, external;
  pneu_params pending;
  pneu_model_snapshot *model;
  int n, ng;
  double data[]; /* y[n], then g_prev[ng] */
};

/* s if it is one of f's live copies, else NULL (s itself is never read before this). */
static fmu_snapshot *own_snapshot(const fmu_inst *f, const void *s) {
  for (fmu_snapshot *k = f->snapshots; k; k = k->next)
    if ((const void *)k == s) return k;
  return NULL;
}

/* The instance's part of a state copied into s (save) or back from it. */
static void exchange(fmu_snapshot *s, fmu_inst *f, int save) {
#define X_(field) \
  if (save) s->field = f->field; \
  else f->field = s->field;
  X_(state) X_(t) X_(tol) X_(events) X_(params_dirty) X_(inputs_dirty) X_(external) X_(pending)
#undef X_
  double *y = s->data, *g = s->data + f->n;
  const size_t ny = (size_t)f->n * sizeof *y, ng = (size_t)f->ng * sizeof *g;
  memcpy(save ? y : f->y, save ? f->y : y, ny);
  memcpy(save ? g : f->g_prev, save ? f->g_prev : g, ng);
}

int fmu_get_fmu_state(fmu_inst *f, void **state, const char *fn) {
  int st = fmu_check(f, FMU_INSTANTIATED | FMU_INIT | FMU_EVENT | FMU_CONT | FMU_STEP |
                            FMU_TERMINATED, fn);
  if (st) return st;
  if (!state) return fmu_error(f, "%s: NULL pointer for the FMU state", fn);
  fmu_snapshot *s = NULL;
  if (*state && !(s = own_snapshot(f, *state)))
    return fmu_error(f, "%s: *FMUState is not NULL and not a state of this instance (freed, "
                        "or of another instance)", fn);
  if (f->state == FMU_STEP && (st = start_integrator(f, fn))) {
    f->state = FMU_ERROR;
    return st;
  }
  if (!s) {
    s = calloc(1, sizeof *s + (size_t)(f->n + f->ng + 1) * sizeof(double));
    if (!s || !(s->model = pneu_model_snapshot_take(f->m))) {
      free(s);
      return fmu_error(f, "%s: out of memory", fn);
    }
    s->n = f->n;
    s->ng = f->ng;
    s->next = f->snapshots;
    f->snapshots = s;
  }
  exchange(s, f, 1);
  pneu_model_snapshot_update(s->model, f->m);
  *state = s;
  fmu_logf(f, "logCalls", "%s at t = %.9g s (%s)", fn, f->t, state_name(f->state));
  return FMU_OK;
}

int fmu_set_fmu_state(fmu_inst *f, const void *state, const char *fn) {
  if (!f) return FMU_ERR;
  if (!state) return fmu_error(f, "%s: NULL FMU state", fn);
  fmu_snapshot *s = own_snapshot(f, state);
  if (!s)
    return fmu_error(f, "%s: not a state of this instance (freed, or of another instance)", fn);
  if (s->n != f->n || s->ng != f->ng)
    return fmu_error(f, "%s: the state has %d states and %d indicators, the model %d and %d", fn,
                     s->n, s->ng, f->n, f->ng);
  pneu_error err;
  if (pneu_model_snapshot_restore(f->m, s->model, &err) != PNEU_OK)
    return fmu_error(f, "%s: %s", fn, err.message);
  exchange(s, f, 0);
  int st;
  if (f->state == FMU_STEP && (st = start_integrator(f, fn))) {
    f->state = FMU_ERROR;
    return st;
  }
  fmu_logf(f, "logCalls", "%s: back at t = %.9g s (%s)", fn, f->t, state_name(f->state));
  return FMU_OK;
}

int fmu_free_fmu_state(fmu_inst *f, void **state, const char *fn) {
  if (!f) return FMU_ERR;
  if (!state || !*state) return FMU_OK; /* a NULL pointer: the call is ignored */
  fmu_snapshot **at = &f->snapshots;
  while (*at && (void *)*at != *state) at = &(*at)->next;
  if (!*at) return fmu_error(f, "%s: not a state of this instance (freed, or of another instance)", fn);
  fmu_snapshot *s = *at;
  *at = s->next;
  pneu_model_snapshot_free(s->model);
  free(s);
  *state = NULL;
  return FMU_OK;
}
