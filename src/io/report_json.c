/*
 * The five-stage report as JSON (pneu_report_write_json, include/pneudrive/report.h), written
 * atomically. Kept apart from report.c so that the analysis stays free of I/O.
 *
 * Numbers are SI (or, in the engineering unit set, the keys in m and Pa renamed and converted as
 * the trace CSV's columns are: src/io/engunits.c) with 12 significant digits (well below the model's accuracy, free of the
 * binary noise of %.17g); a value that is not known (absent stage, no stop) is null.
 */
#include <errno.h>
#include <jansson.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "io/engunits.h"
#include "pneudrive/io.h"
#include "pneudrive/output.h"
#include "pneudrive/report.h"

static json_t *num(double v) { return isfinite(v) ? json_real(v) : json_null(); }

/* Add key: value, taking the reference; 0 on failure. */
static int put(json_t *obj, const char *key, json_t *v) {
  return v && json_object_set_new(obj, key, v) == 0;
}

static json_t *build(const pneu_report *rep, const pneu_result *res) {
  json_t *root = json_object(), *stages = json_array(), *fin = json_object(),
         *solver = json_object();
  int ok = root && stages && fin && solver;
  for (int s = 0; ok && s < PNEU_STAGE_COUNT; ++s) {
    const pneu_stage_report *st = &rep->stage[s];
    json_t *o = json_object();
    ok = o && json_array_append_new(stages, o) == 0;
    ok = ok && put(o, "name", json_string(pneu_stage_name(s)));
    ok = ok && put(o, "present", json_boolean(st->present));
    ok = ok && put(o, "t_start_s", num(st->t_start));
    ok = ok && put(o, "t_end_s", num(st->t_end));
    ok = ok && put(o, "v_mean_m_s", num(st->v_mean));
    ok = ok && put(o, "v_max_m_s", num(st->v_max));
    ok = ok && put(o, "v_min_m_s", num(st->v_min));
    ok = ok && put(o, "p1_end_Pa", num(st->p1_end));
    ok = ok && put(o, "p2_end_Pa", num(st->p2_end));
    ok = ok && put(o, "x_end_m", num(st->x_end));
  }
  double t_stop = res ? (res->stopped ? res->t_stop : NAN) : rep->t_stop;
  double x_stop = res ? res->x_stop : rep->x_stop;
  double x_target = res ? res->x_target : NAN;
  double error = res ? res->error : NAN;
  ok = ok && put(fin, "t_stop_s", num(t_stop)) && put(fin, "x_stop_m", num(x_stop)) &&
       put(fin, "x_target_m", num(x_target)) && put(fin, "error_m", num(error));
  if (res) /* the dwell (pneu_result.positioned) */
    ok = ok && put(fin, "positioned", json_boolean(res->positioned)) &&
         put(fin, "error_held_m", num(res->error_held)) &&
         put(fin, "t_left_band_s", num(res->t_left_band)) && put(fin, "x_end_m", num(res->x_end)) &&
         put(fin, "t_end_s", num(res->t_end)) &&
         /* the air (with a trace; pneu_result.cycle_*: the return stroke and the exhaust) */
         put(fin, "air_kg", num(res->air_kg)) &&
         put(fin, "return_air_kg", num(res->return_air_kg)) &&
         put(fin, "air_cycle_kg", num(res->cycle_air_kg)) &&
         put(fin, "exhaust_cycle_kg", num(res->cycle_exhaust_kg));
  if (res)
    ok = ok && put(solver, "steps", json_integer(res->stats.steps)) &&
         put(solver, "rhs_evals", json_integer(res->stats.rhs_evals)) &&
         put(solver, "events", json_integer(res->stats.events));
  else
    ok = ok && put(solver, "steps", json_null()) && put(solver, "rhs_evals", json_null()) &&
         put(solver, "events", json_null());
  if (ok) {
    ok = json_object_set(root, "stages", stages) == 0 && json_object_set(root, "final", fin) == 0 &&
         json_object_set(root, "solver", solver) == 0;
  }
  json_decref(stages);
  json_decref(fin);
  json_decref(solver);
  if (!ok) {
    json_decref(root);
    return NULL;
  }
  return root;
}

/* In the engineering set: every real under a unit-carrying key in m or Pa (the stages', the
 * final block's), renamed and converted in place, objects and arrays walked through. */
static int to_units(json_t *v, int gauge, double p_atm) {
  if (json_is_array(v)) {
    for (size_t i = 0; i < json_array_size(v); ++i)
      if (!to_units(json_array_get(v, i), gauge, p_atm)) return 0;
    return 1;
  }
  if (!json_is_object(v)) return 1;
  const char *keys[64];
  size_t n = 0;
  const char *k;
  json_t *x;
  json_object_foreach(v, k, x) {
    if (!to_units(x, gauge, p_atm)) return 0;
    if (n < sizeof keys / sizeof keys[0]) keys[n++] = k;
  }
  for (size_t i = 0; i < n; ++i) {
    char eng[80];
    double scale, offset;
    int g;
    if (!pneu_eng_column(keys[i], gauge, eng, sizeof eng, &scale, &offset, &g)) continue;
    json_t *old = json_object_get(v, keys[i]);
    json_t *nv = json_is_real(old)
                     ? json_real((json_real_value(old) - (g ? p_atm : 0)) * scale + offset)
                     : json_incref(old); /* null stays null */
    if (!nv || json_object_set_new(v, eng, nv) != 0 || json_object_del(v, keys[i]) != 0)
      return 0;
  }
  return 1;
}

/* The "units" block: what each kind of key is in. */
static json_t *units_block(int units, int gauge, double p_atm) {
  pneu_unit_out len, pa, ref;
  pneu_unit_out_of("m", units, 0, 0, &len);
  pneu_unit_out_of("Pa", units, gauge, p_atm, &pa);
  pneu_unit_out_of("Pa", units, 0, 0, &ref);
  json_t *b = json_pack("{s:s, s:s, s:s, s:s, s:s, s:s, s:s}", "set",
                        units == PNEU_UNITS_ENGINEERING ? "engineering" : "si",
                        "pressure_reference", pa.gauge ? "gauge" : "absolute", "length", len.name,
                        "pressure", pa.name, "time", "s", "speed", "m/s", "mass", "kg");
  if (b && isfinite(p_atm) && /* the gauge reference, where it is known */
      (!put(b, "p_atm", json_real(pneu_unit_out_value(&ref, p_atm))) ||
       !put(b, "p_atm_unit", json_string(ref.name)))) {
    json_decref(b);
    b = NULL;
  }
  return b;
}

typedef struct doc_ctx {
  json_t *doc;
  const char *path;
} doc_ctx;

static pneu_status write_doc(FILE *f, void *ctx, pneu_error *err) {
  const doc_ctx *c = ctx;
  errno = 0;
  if (json_dumpf(c->doc, f, JSON_INDENT(2) | JSON_REAL_PRECISION(12)) != 0 ||
      fputc('\n', f) == EOF) {
    int e = errno ? errno : EIO;
    return pneu_error_set(err, PNEU_EIO, "cannot write report JSON %s: %s", c->path, strerror(e));
  }
  return PNEU_OK;
}

pneu_status pneu_report_write_json(const pneu_report *rep, const pneu_result *res,
                                   const char *path, pneu_error *err) {
  /* p_atm is not known here: not in the units block */
  return pneu_report_write_json_units(rep, res, path, PNEU_UNITS_SI, 0, NAN, err);
}

pneu_status pneu_report_write_json_units(const pneu_report *rep, const pneu_result *res,
                                         const char *path, int units, int gauge, double p_atm,
                                         pneu_error *err) {
  if (!rep || !path)
    return pneu_error_set(err, PNEU_EINVAL, "write report JSON: no report or no path");
  if (units != PNEU_UNITS_SI && units != PNEU_UNITS_ENGINEERING)
    return pneu_error_set(err, PNEU_EINVAL, "write report JSON %s: unknown unit set %d", path,
                          units);
  gauge = gauge && units == PNEU_UNITS_ENGINEERING;
  json_t *doc = build(rep, res);
  if (doc && (json_object_set_new(doc, "units", units_block(units, gauge, p_atm)) != 0 ||
              (units == PNEU_UNITS_ENGINEERING && !to_units(doc, gauge, p_atm)))) {
    json_decref(doc);
    doc = NULL;
  }
  if (!doc) return pneu_error_set(err, PNEU_ENOMEM, "write report JSON %s: out of memory", path);
  doc_ctx c = {doc, path};
  pneu_status st = pneu_file_write_atomic(path, write_doc, &c, err);
  json_decref(doc);
  return st;
}
