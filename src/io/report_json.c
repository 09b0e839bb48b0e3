/*
 * The five-stage report as JSON (pneu_report_write_json, include/pneudrive/report.h), written
 * atomically. Kept apart from report.c so that the analysis stays free of I/O.
 *
 * Numbers are SI with 12 significant digits (well below the model's accuracy, free of the
 * binary noise of %.17g); a value that is not known (absent stage, no stop) is null.
 */
#include <errno.h>
#include <jansson.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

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
  if (!rep || !path)
    return pneu_error_set(err, PNEU_EINVAL, "write report JSON: no report or no path");
  json_t *doc = build(rep, res);
  if (!doc) return pneu_error_set(err, PNEU_ENOMEM, "write report JSON %s: out of memory", path);
  doc_ctx c = {doc, path};
  pneu_status st = pneu_file_write_atomic(path, write_doc, &c, err);
  json_decref(doc);
  return st;
}
