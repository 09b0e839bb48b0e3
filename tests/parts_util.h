/*
 * What the parts' tests share (test_dirvalve.c, test_lift.c) beyond test_util.h: the circuit's
 * chambers, edges and states by name, a simulator started at t = 0, the events of a trace, and
 * the check that BDF and RK45 agree over a cycle.
 */
#ifndef PNEU_TESTS_PARTS_UTIL_H
#define PNEU_TESTS_PARTS_UTIL_H

#include <math.h>
#include <string.h>

#include "pneudrive/pneudrive.h"
#include "test_util.h"

#include "circuit/circuit.h"
#include "circuit/jacobian.h"
#include "solve/sim_internal.h"

/** The state index of chamber name's pressure. */
static inline int ip(const pneu_circuit *c, const char *name) {
  const int i = pneu_net_find_node(&c->net, name);
  assert_true(i >= 0);
  return c->net.node[i].ch.ip;
}

static inline int edge(const pneu_circuit *c, const char *name) {
  const int k = pneu_net_find_edge(&c->net, name);
  assert_true(k >= 0);
  return k;
}

static inline int state_of(const pneu_circuit *c, const char *name) {
  for (int i = 0; i < c->L.n; ++i)
    if (strcmp(c->state_name[i], name) == 0) return i;
  fail_msg("no state %s", name);
  return -1;
}

/** A simulator of p at its initial state, restarted at t = 0 (*c, *y its circuit and state). */
static inline pneu_sim *start_sim(const pneu_params *p, pneu_circuit **c, double **y) {
  pneu_error err;
  pneu_sim *s = NULL;
  assert_int_equal(pneu_sim_create(&s, p, &err), PNEU_OK);
  *c = pneu_sim_circuit(s);
  *y = pneu_sim_state(s);
  pneu_circuit_initial(*c, *y);
  assert_int_equal(pneu_sim_step_restart(s, 0.0, 1, &err), PNEU_OK);
  return s;
}

/** Integrate s to tout, every event to on_event(ud, ev). */
static inline void step_to(pneu_sim *s, double *t, double tout, pneu_sim_event_fn on_event,
                           void *ud) {
  pneu_error err;
  if (pneu_sim_step_to(s, t, tout, on_event, ud, &err)) fail_msg("%s", err.message);
}

static inline const pneu_event *find_event(const pneu_trace *tr, const char *what, int nth) {
  for (size_t i = 0; i < tr->nevents; ++i)
    if (strstr(tr->events[i].what, what) && nth-- == 0) return &tr->events[i];
  return NULL;
}

/** A circuit of p at its initial state y (test_free it). */
static inline pneu_circuit *new_circuit(const pneu_params *p, double *y) {
  pneu_circuit *c = test_malloc(sizeof *c);
  pneu_circuit_init(c, p);
  pneu_circuit_initial(c, y);
  return c;
}

/** The analytic Jacobian at (t, y) against central differences of the right-hand side, rows and
 * columns idx[0 .. n - 1] (steps 1e-6 of each state, at least 1e-6), relative 1e-6; an entry
 * both sides give as zero is skipped; at least one of each column's entries nonzero. */
static inline void jacobian_columns(const pneu_circuit *c, double t, const double *y,
                                    const int *idx, int n) {
  const int ns = c->L.n;
  double *J = test_malloc(sizeof(double) * (size_t)(ns * ns));
  pneu_circuit_jacobian(c, t, y, J);
  for (int k = 0; k < n; ++k) {
    const int j = idx[k];
    double f1[PNEU_MAX_STATES], f2[PNEU_MAX_STATES], yy[PNEU_MAX_STATES];
    const double h = 1e-6 * fmax(fabs(y[j]), 1.0);
    memcpy(yy, y, sizeof(double) * (size_t)ns);
    yy[j] = y[j] + h;
    pneu_circuit_rhs(c, t, yy, f1);
    yy[j] = y[j] - h;
    pneu_circuit_rhs(c, t, yy, f2);
    int nonzero = 0;
    for (int m = 0; m < n; ++m) {
      const int i = idx[m];
      const double fd = (f1[i] - f2[i]) / (2 * h), an = J[i * ns + j];
      print_message("d f[%s]/d %s: analytic %.9g, central differences %.9g\n", c->state_name[i],
                    c->state_name[j], an, fd);
      if (fd == 0.0 && an == 0.0) continue;
      ++nonzero;
      assert_rel(an, fd, 1e-6);
    }
    assert_true(nonzero > 0);
  }
  test_free(J);
}

/** BDF and RK45 on the whole cycle of p: the carriage's stop within 0.1 mm, each chamber's
 * final pressure within 1e-3 relative, and the events evs[0 .. n - 1] within 1e-4 s. */
static inline void solvers_agree_on(pneu_params *p, const char *const *evs, size_t n) {
  pneu_trace tb, tr;
  pneu_result rb, rr;
  p->sim.solver = PNEU_SOLVER_BDF;
  run_cycle(p, &tb, &rb);
  p->sim.solver = PNEU_SOLVER_RK45;
  run_cycle(p, &tr, &rr);
  print_message("stop: BDF %.9f m, RK45 %.9f m\n", rb.x_stop, rr.x_stop);
  assert_true(fabs(rb.x_stop - rr.x_stop) < 1e-4);
  for (size_t k = 0; k < n; ++k) {
    const pneu_event *a = find_event(&tb, evs[k], 0), *b = find_event(&tr, evs[k], 0);
    assert_non_null(a);
    assert_non_null(b);
    print_message("%-18s BDF %.9f s, RK45 %.9f s\n", evs[k], a->t, b->t);
    assert_true(fabs(a->t - b->t) < 1e-4);
  }
  const int nc = pneu_trace_ncols(&tb);
  assert_int_equal(nc, pneu_trace_ncols(&tr));
  const double *lb = tb.data + (tb.rows - 1) * (size_t)nc;
  const double *lr = tr.data + (tr.rows - 1) * (size_t)nc;
  int checked = 0;
  for (int j = 0; j < nc; ++j) {
    const char *cn = tb.cols[j].name;
    if (cn[0] != 'p' || !strstr(cn, "_Pa")) continue;
    ++checked;
    if (!(fabs(lb[j] - lr[j]) <= 1e-3 * fabs(lb[j])))
      fail_msg("%s at the end: BDF %.3f Pa, RK45 %.3f Pa", cn, lb[j], lr[j]);
  }
  assert_true(checked > 5);
  pneu_trace_free(&tb);
  pneu_trace_free(&tr);
}

#endif
