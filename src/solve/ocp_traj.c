/*
 * One cycle of the direct method, stepped (src/solve/ocp_traj.h).
 *
 * pneu_sim_run's loop, on the stepping interface of src/solve/sim_internal.h: the integrator is
 * the same (its internal steps do not depend on where it is asked for output), every event is
 * located and handled by the same code, the integrator is asked for the state where
 * pneu_sim_run without a trace asks (the end until the stop), the stop and the dwell follow the
 * same rules (x sampled at every output instant and event after the stop), so t_stop, x_stop
 * and the held error are pneu_sim_run's (tests/test_ocp_adjoint.c: 1e-9 s). What it adds:
 *
 *   the first rest: the first instant the sliding carriage's speed falls to zero, and there the
 *   holding margin m = F_static + F_brake - |F| (F the force on the carriage without friction,
 *   src/mech/body.c's stick rule: m >= 0 it sticks, m < 0 it slides on). The cycle time t_stop
 *   jumps where m crosses 0 (sliding back, the carriage rests again a few ms later); t_rest and
 *   m do not: the direct method minimises t_rest with m >= 0 as a constraint, where
 *   t_rest = t_stop (docs/optimal.md §3a);
 *
 *   the trajectory for the costate: the state every dt and at each switch, with the modes in
 *   force on each segment between switches.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "solve/ocp_traj.h"
#include "solve/sim_internal.h"

void pneu_ocp_traj_free(ocp_traj *tr) {
  free(tr->t);
  free(tr->y);
  free(tr->seg);
  free(tr->m);
  free(tr->sw);
  tr->t = tr->y = NULL;
  tr->seg = NULL;
  tr->m = NULL;
  tr->sw = NULL;
  tr->ns = tr->cap = tr->nm = tr->mcap = tr->nsw = tr->swcap = 0;
}

double pneu_ocp_margin(const pneu_circuit *c, const double *y) {
  pneu_eval e;
  pneu_circuit_eval(c, y, &e);
  /* the stick rule of src/mech/body.c, with the pad's force if it holds the carriage */
  return pneu_body_hold_margin(&c->body[c->ctl].body, e.F_body[c->ctl],
                               pneu_pad_force(c, &e, c->ctl));
}

/* Grow an array of *cap elements of `size` to hold `need`; 0 on failure. */
static int grow(void **p, int *cap, int need, size_t size) {
  if (need <= *cap) return 1;
  int nc = *cap ? 2 * *cap : 1024;
  while (nc < need) nc *= 2;
  void *q = realloc(*p, (size_t)nc * size);
  if (!q) return 0;
  *p = q;
  *cap = nc;
  return 1;
}

static int push_segment(ocp_traj *tr, const pneu_modes *m) {
  if (!grow((void **)&tr->m, &tr->mcap, tr->nm + 1, sizeof *tr->m)) return 0;
  tr->m[tr->nm++] = *m;
  return 1;
}

static int push_sample(ocp_traj *tr, double t, const double *y) {
  if (tr->ns + 1 > tr->cap) {
    const int nc = tr->cap ? 2 * tr->cap : 4096;
    double *nt = realloc(tr->t, (size_t)nc * sizeof *nt);
    if (!nt) return 0;
    tr->t = nt;
    int *ns = realloc(tr->seg, (size_t)nc * sizeof *ns);
    if (!ns) return 0;
    tr->seg = ns;
    double *ny = realloc(tr->y, (size_t)nc * (size_t)tr->n * sizeof *ny);
    if (!ny) return 0;
    tr->y = ny;
    tr->cap = nc;
  }
  tr->t[tr->ns] = t;
  tr->seg[tr->ns] = tr->nm - 1;
  memcpy(tr->y + (size_t)tr->n * (size_t)tr->ns, y, (size_t)tr->n * sizeof *y);
  ++tr->ns;
  return 1;
}

typedef struct run_ctx {
  pneu_circuit *c;
  const double *y;
  ocp_cycle *out;
  ocp_traj *tr;
  int carriage;   /* the carriage's mode at the last event */
  int held;       /* after the stop: the dwell */
  int failed;     /* out of memory storing the trajectory */
  double t_final; /* the end of the run */
  double t_group; /* the time of the last switch stored */
} run_ctx;

static void dwell_x(run_ctx *r, double x) {
  const double e = x - r->c->p.control.x_target;
  if (!(fabs(e) <= fabs(r->out->error_held))) r->out->error_held = e;
}

static int sliding(int mode) { return mode == PNEU_BODY_SLIP_POS || mode == PNEU_BODY_SLIP_NEG; }

static void on_event(void *ud, const pneu_event *ev) {
  run_ctx *r = ud;
  pneu_circuit *c = r->c;
  ocp_cycle *o = r->out;
  const double *y = r->y;
  if (r->held && ev->t <= r->t_final) dwell_x(r, ev->x);
  const int first_rest = !o->rested && sliding(r->carriage) && c->m.body[c->ctl] != r->carriage;
  ocp_traj *tr = r->tr;
  if (tr && !o->rested && !r->failed && ev->t != r->t_group) { /* a new switch */
    const int before = tr->nm - 1;
    if (!push_sample(tr, ev->t, y) || !push_segment(tr, &c->m) ||
        !grow((void **)&tr->sw, &tr->swcap, tr->nsw + 1, sizeof *tr->sw)) {
      r->failed = 1;
    } else {
      tr->seg[tr->ns - 1] = tr->nm - 1;
      tr->sw[tr->nsw++] = (ocp_switch){ev->t, tr->ns - 1, before, tr->nm - 1};
      r->t_group = ev->t;
    }
  } else if (tr && !o->rested && !r->failed && ev->t == r->t_group) {
    tr->m[tr->nm - 1] = c->m; /* a later event of the same instant: the modes after all */
  }
  r->carriage = c->m.body[c->ctl];
  if (first_rest) {
    o->rested = 1;
    o->t_rest = ev->t;
    o->x_rest = y[pneu_circuit_cx(c)];
    o->margin = pneu_ocp_margin(c, y);
  }
  if (isnan(o->t_engaged) && c->m.alpha[0]) o->t_engaged = ev->t;
  if (!o->stopped && c->m.stopped) {
    const pneu_sim_params *sp = &c->p.sim;
    const double dwell = c->p.control.dwell;
    o->stopped = 1;
    o->t_stop = ev->t;
    o->x_stop = y[pneu_circuit_cx(c)];
    o->valves_final = pneu_plc_final(&c->m.plc);
    o->error_held = o->x_stop - c->p.control.x_target;
    r->t_final = dwell > sp->t_hold ? ev->t + dwell : fmin(sp->t_end, ev->t + sp->t_hold);
    r->held = 1;
  }
}

pneu_status pneu_ocp_cycle_run(pneu_sim *sim, const pneu_params *q, ocp_traj *tr, ocp_cycle *out,
                          pneu_error *err) {
  pneu_status st = pneu_sim_set_params(sim, q, err);
  if (st) return st;
  pneu_circuit *c = pneu_sim_circuit(sim);
  double *y = pneu_sim_state(sim);
  *out = (ocp_cycle){.t_rest = NAN, .x_rest = NAN, .margin = NAN, .t_engaged = NAN,
                     .t_stop = NAN, .x_stop = NAN, .error_held = NAN};
  pneu_circuit_initial(c, y);
  if ((st = pneu_sim_step_restart(sim, 0.0, 1, err))) return st;
  run_ctx r = {.c = c, .y = y, .out = out, .tr = tr, .carriage = c->m.body[c->ctl],
               .t_final = q->sim.t_end, .t_group = -1.0};
  if (tr) {
    tr->n = c->L.n;
    tr->ns = tr->nm = tr->nsw = 0;
    if (!push_segment(tr, &c->m) || !push_sample(tr, 0.0, y))
      return pneu_error_set(err, PNEU_ENOMEM, "out of memory (trajectory)");
  }
  /* where the integrator is asked for the state: as pneu_sim_run without a trace, the end
   * until the stop (the located roots, hence the trajectory, depend on it by ~1e-6 s), then
   * every sim.dt_out for the dwell; with a stored trajectory every tr->dt */
  const double dt = tr ? tr->dt : q->sim.dt_out;
  double t = 0.0;
  long k = 1;
  while (t < r.t_final && !(tr && out->rested)) {
    double tout = r.t_final;
    if (tr || r.held) {
      if ((double)k * dt <= t) k = (long)floor(t / dt) + 1;
      while ((double)k * dt <= t) ++k;
      tout = fmin((double)k * dt, r.t_final);
    }
    if ((st = pneu_sim_step_to(sim, &t, tout, on_event, &r, err))) return st;
    if (r.failed) return pneu_error_set(err, PNEU_ENOMEM, "out of memory (trajectory)");
    if (r.held && t <= r.t_final) dwell_x(&r, y[pneu_circuit_cx(c)]);
    if (tr && !out->rested) {
      /* modes changed without an event (none reported): a segment from here */
      if (memcmp(&tr->m[tr->nm - 1], &c->m, sizeof c->m) != 0 && !push_segment(tr, &c->m))
        return pneu_error_set(err, PNEU_ENOMEM, "out of memory (trajectory)");
      if (!push_sample(tr, t, y))
        return pneu_error_set(err, PNEU_ENOMEM, "out of memory (trajectory)");
    }
  }
  return PNEU_OK;
}
