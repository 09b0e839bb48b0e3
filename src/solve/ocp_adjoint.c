/*
 * The costate of the direct method's solution (src/solve/ocp_adjoint.h; docs/optimal.md §3a).
 *
 * A terminal function φ(y(t_f)) of the first rest t_f (the event v = 0 that ends the sliding,
 * g(y) = v): its costate λ(t) = ∂φ/∂y(t) satisfies, between switches, λ' = -Aᵀλ with A = ∂f/∂y
 * of the modes in force (the analytic Jacobian, src/circuit/jacobian.c; difference quotients of
 * the derivatives for the energy balance), and at the end
 *     λ(t_f-) = ∇φ - e_v·(∇φ·f- + φ_t)/a,   a = f-[v] (the deceleration before the rest),
 * i.e. -e_v/a for φ = t_f, e_x for φ = x(t_f), ∇m - e_v·(∇m·f-)/a for the margin m.
 * At a switch located at τ by an indicator g(t, y) = 0 (state continuous, derivatives f- -> f+)
 *     λ(τ-) = λ(τ+) - g_y·(λ(τ+)·(f- - f+)) / (g_t + g_y·f-)
 * (a perturbation δy moves the switch by δτ = -g_y·δy/(g_t + g_y·f-) and the state after it by
 * (f- - f+)·δτ); a switch in time alone (g_y = 0: the rate grid, the brake command at t_brake)
 * leaves λ continuous. The indicator that crossed is the one of the modes before whose sign
 * changed since the sample before; g_y and g_t by central differences.
 *
 * Discretisation: implicit Euler backwards on the stored samples (every tr->dt and at each
 * switch), (I - h·A_kᵀ)·λ_k = λ_k+1: first order, stable for the stiff pressure states. Its
 * accuracy is checked where it is used: the gradients from λ against central differences of
 * whole runs (tests/test_ocp_adjoint.c).
 *
 * The Hamiltonian H = λ·f depends on the rate s of the grid only through the spool position u,
 * u' = s·r while the spool moves (r the stepper's maximum rate, propvalve.c): σ = ∂H/∂s = r·λ_u
 * there, and 0 where the spool stands at its stop or follows the brake command (speed 1 to its
 * centre). ∂φ/∂s_k = ∫ σ dt over interval k.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "circuit/jacobian.h"
#include "solve/ocp_adjoint.h"
#include "solve/sim_internal.h"

void pneu_ocp_costate_free(ocp_costate *cs) {
  free(cs->lam);
  free(cs->lam_left);
  cs->lam = cs->lam_left = NULL;
  cs->ns = 0;
}

/* fn (the derivatives or the indicators) at y ± h·e_j into fp, fm (y restored); h, 1e-7 of
 * the state's scale. */
typedef void (*circuit_fn)(const pneu_circuit *c, double t, const double *y, double *out);
static double central(const pneu_circuit *c, circuit_fn fn, double t, double *y, int j,
                      double *fp, double *fm) {
  const double yj = y[j], h = 1e-7 * c->scale[j];
  y[j] = yj + h;
  fn(c, t, y, fp);
  y[j] = yj - h;
  fn(c, t, y, fm);
  y[j] = yj;
  return h;
}

static void jacobian(const pneu_circuit *c, double t, const double *y, double *J, double *w) {
  const int n = c->L.n;
  if (c->p.gas.thermal != PNEU_THERMAL_ENERGY) {
    pneu_circuit_jacobian(c, t, y, J);
    return;
  }
  double *yp = w, *fp = w + n, *fm = w + 2 * n;
  memcpy(yp, y, (size_t)n * sizeof *y);
  for (int j = 0; j < n; ++j) {
    const double h = central(c, pneu_circuit_rhs, t, yp, j, fp, fm);
    for (int i = 0; i < n; ++i) J[i * n + j] = (fp[i] - fm[i]) / (2 * h);
  }
}

/* Solve M·X = B in place (M n×n row-major, B n×m row-major), partial pivoting. */
static void solve(int n, int m, double *M, double *B) {
  for (int k = 0; k < n; ++k) {
    int p = k;
    for (int i = k + 1; i < n; ++i)
      if (fabs(M[i * n + k]) > fabs(M[p * n + k])) p = i;
    if (p != k) {
      for (int j = 0; j < n; ++j) {
        const double s = M[k * n + j];
        M[k * n + j] = M[p * n + j], M[p * n + j] = s;
      }
      for (int j = 0; j < m; ++j) {
        const double s = B[k * m + j];
        B[k * m + j] = B[p * m + j], B[p * m + j] = s;
      }
    }
    const double d = M[k * n + k];
    if (d == 0.0) continue;
    for (int i = k + 1; i < n; ++i) {
      const double f = M[i * n + k] / d;
      if (f == 0.0) continue;
      for (int j = k; j < n; ++j) M[i * n + j] -= f * M[k * n + j];
      for (int j = 0; j < m; ++j) B[i * m + j] -= f * B[k * m + j];
    }
  }
  for (int k = n - 1; k >= 0; --k) {
    const double d = M[k * n + k];
    for (int j = 0; j < m; ++j) {
      double s = B[k * m + j];
      for (int i = k + 1; i < n; ++i) s -= M[k * n + i] * B[i * m + j];
      B[k * m + j] = d != 0.0 ? s / d : 0.0;
    }
  }
}

static double dot(int n, const double *a, const double *b) {
  double s = 0.0;
  for (int i = 0; i < n; ++i) s += a[i] * b[i];
  return s;
}

/* The indicator of modes c that crossed zero between (t0, y0) and (t1, y1), -1 if none; its
 * gradient gy and time derivative *gt at (t1, y1). */
static int crossed(const pneu_circuit *c, double t0, const double *y0, double t1,
                   const double *y1, double *gy, double *gt, double *w) {
  const int n = c->L.n, nr = c->nroots;
  double *g0 = w, *g1 = w + PNEU_MAX_ROOTS, *gp = w + 2 * PNEU_MAX_ROOTS,
         *gm = w + 3 * PNEU_MAX_ROOTS, *yp = w + 4 * PNEU_MAX_ROOTS;
  pneu_circuit_roots(c, t0, y0, g0);
  pneu_circuit_roots(c, t1, y1, g1);
  int best = -1;
  double q = INFINITY;
  for (int i = 0; i < nr; ++i) {
    if (g0[i] == 0.0 || (g1[i] != 0.0 && (g0[i] > 0) == (g1[i] > 0))) continue;
    const double r = fabs(g1[i]) / fabs(g0[i] - g1[i]);
    if (r < q) q = r, best = i;
  }
  if (best < 0) return -1;
  memcpy(yp, y1, (size_t)n * sizeof *y1);
  for (int j = 0; j < n; ++j) {
    const double h = central(c, pneu_circuit_roots, t1, yp, j, gp, gm);
    gy[j] = (gp[best] - gm[best]) / (2 * h);
  }
  const double ht = 1e-9 * fmax(1.0, t1);
  pneu_circuit_roots(c, t1 + ht, y1, gp);
  pneu_circuit_roots(c, t1 - ht, y1, gm);
  *gt = (gp[best] - gm[best]) / (2 * ht);
  return best;
}

pneu_status pneu_ocp_costate_solve(pneu_sim *sim, const ocp_traj *tr, ocp_costate *cs,
                              pneu_error *err) {
  const int n = tr->n, K = tr->ns - 1, m = OCP_NF;
  cs->n = n;
  cs->ns = tr->ns;
  cs->lam = calloc((size_t)tr->ns * m * n, sizeof *cs->lam);
  cs->lam_left = calloc((size_t)tr->ns * m * n, sizeof *cs->lam_left);
  /* the sim's own circuit, its modes set to each segment's and restored at the end (the next
   * run starts from pneu_circuit_initial anyway) */
  pneu_circuit *c = pneu_sim_circuit(sim);
  const pneu_modes saved = c->m;
  double *M = malloc((size_t)n * n * sizeof *M), *w = malloc((size_t)(8 * PNEU_MAX_ROOTS + 8 * n) * sizeof *w);
  double *B = malloc((size_t)n * m * sizeof *B), *fm = malloc(2 * (size_t)n * sizeof *fm);
  if (!cs->lam || !cs->lam_left || !M || !w || !B || !fm || K < 1 || tr->nsw < 1) {
    free(M), free(w), free(B), free(fm);
    pneu_ocp_costate_free(cs);
    return pneu_error_set(err, K < 1 ? PNEU_EINVAL : PNEU_ENOMEM,
                          K < 1 ? "costate: no trajectory to a rest" : "out of memory (costate)");
  }
  double *fp = fm + n;
  /* the end: the first rest, the last switch (modes before: sliding) */
  const ocp_switch *last = &tr->sw[tr->nsw - 1];
  const double *yf = tr->y + (size_t)n * K, tf = tr->t[K];
  c->m = tr->m[last->seg_before];
  pneu_circuit_rhs(c, tf, yf, fm);
  const double a = fm[pneu_circuit_cv(c)];
  double *lf = cs->lam_left + (size_t)K * m * n;
  lf[OCP_F_TIME * n + pneu_circuit_cv(c)] = -1.0 / a;
  lf[OCP_F_POS * n + pneu_circuit_cx(c)] = 1.0;
  {
    double *gm = lf + OCP_F_MARGIN * n, *yp = w;
    memcpy(yp, yf, (size_t)n * sizeof *yf);
    for (int j = 0; j < n; ++j) {
      const double h = 1e-6 * c->scale[j];
      yp[j] = yf[j] + h;
      const double mp = pneu_ocp_margin(c, yp);
      yp[j] = yf[j] - h;
      gm[j] = (mp - pneu_ocp_margin(c, yp)) / (2 * h);
      yp[j] = yf[j];
    }
    const double s = dot(n, gm, fm) / a;
    gm[pneu_circuit_cv(c)] -= s;
  }
  memcpy(cs->lam + (size_t)K * m * n, lf, (size_t)m * n * sizeof *lf);
  int sw = tr->nsw - 2; /* the switch at or before the sample being computed */
  for (int k = K - 1; k >= 0; --k) {
    const double h = tr->t[k + 1] - tr->t[k];
    const double *yk = tr->y + (size_t)n * k;
    double *lr = cs->lam + (size_t)k * m * n, *ll = cs->lam_left + (size_t)k * m * n;
    const double *next = cs->lam_left + (size_t)(k + 1) * m * n;
    for (int f = 0; f < m; ++f)
      for (int i = 0; i < n; ++i) B[i * m + f] = next[f * n + i];
    if (h > 0) {
      c->m = tr->m[tr->seg[k]];
      jacobian(c, tr->t[k], yk, M, w);
      /* M := I - h·Aᵀ */
      for (int i = 0; i < n; ++i)
        for (int j = i; j < n; ++j) {
          const double aij = M[i * n + j], aji = M[j * n + i];
          M[i * n + j] = (i == j) - h * aji;
          M[j * n + i] = (i == j) - h * aij;
        }
      solve(n, m, M, B);
    }
    for (int f = 0; f < m; ++f)
      for (int i = 0; i < n; ++i) lr[f * n + i] = B[i * m + f];
    memcpy(ll, lr, (size_t)m * n * sizeof *lr);
    while (sw >= 0 && tr->sw[sw].k > k) --sw;
    if (sw < 0 || tr->sw[sw].k != k || k == 0) continue;
    /* the jump at the switch of sample k */
    const ocp_switch *s = &tr->sw[sw];
    int kp = k - 1;
    while (kp > 0 && tr->t[kp] >= s->t) --kp;
    c->m = tr->m[s->seg_after];
    pneu_circuit_rhs(c, s->t, yk, fp);
    c->m = tr->m[s->seg_before];
    pneu_circuit_rhs(c, s->t, yk, fm);
    double *gy = w + 8 * PNEU_MAX_ROOTS, gt = 0.0;
    if (crossed(c, tr->t[kp], tr->y + (size_t)n * kp, s->t, yk, gy, &gt, w) < 0) continue;
    const double den = gt + dot(n, gy, fm);
    if (!(fabs(den) > 0)) continue;
    for (int i = 0; i < n; ++i) fp[i] = fm[i] - fp[i]; /* f- - f+ */
    for (int f = 0; f < m; ++f) {
      const double coef = dot(n, lr + f * n, fp) / den;
      for (int i = 0; i < n; ++i) ll[f * n + i] = lr[f * n + i] - coef * gy[i];
    }
  }
  c->m = saved;
  free(M), free(w), free(B), free(fm);
  return PNEU_OK;
}

/* The spool moves at a rate of the grid on the segment of modes m: ∂u'/∂s = r there. */
static int rate_free(const pneu_modes *m) { return m->prop.dir != 0 && !m->prop.braked; }

double pneu_ocp_sigma(pneu_sim *sim, const ocp_traj *tr, const ocp_costate *cs, const double *w,
                 int k, int *free_) {
  const pneu_circuit *c = pneu_sim_circuit(sim);
  const int n = cs->n, u = c->L.u;
  const double *l = cs->lam + (size_t)k * OCP_NF * n;
  double s = 0.0;
  for (int f = 0; f < OCP_NF; ++f) s += w[f] * l[f * n + u];
  *free_ = rate_free(&tr->m[tr->seg[k]]);
  return pneu_prop_rate(&c->p.control.prop) * s;
}

void pneu_ocp_costate_gradient(pneu_sim *sim, const ocp_traj *tr, const ocp_costate *cs,
                          const pneu_params *q, int N, double tau, double *g) {
  const int n = cs->n, nz = 2 * N + 1;
  const pneu_table *pr = &q->control.profile;
  pneu_circuit *c = pneu_sim_circuit(sim);
  const pneu_modes saved = c->m;
  double *fm = malloc(2 * (size_t)n * sizeof *fm);
  memset(g, 0, (size_t)OCP_NF * nz * sizeof *g);
  if (!fm) {
    for (int j = 0; j < OCP_NF * nz; ++j) g[j] = NAN;
    return;
  }
  double *fp = fm + n;
  const int u = c->L.u;
  const double r = pneu_prop_rate(&q->control.prop);
  /* the rates: σ over each interval, trapezoidal between samples (right limit at t_k, left at
   * t_k+1); the interval of the table point in force, m.prop.phase - 1 */
  for (int k = 0; k + 1 < tr->ns; ++k) {
    const pneu_modes *m = &tr->m[tr->seg[k]];
    const int p = m->prop.phase - 1, j = p - 1; /* table point p = 1 + interval j */
    if (!rate_free(m) || j < 0 || j >= N) continue;
    const double h = tr->t[k + 1] - tr->t[k];
    for (int f = 0; f < OCP_NF; ++f) {
      const double a = cs->lam[((size_t)k * OCP_NF + f) * n + u];
      const double b = cs->lam_left[((size_t)(k + 1) * OCP_NF + f) * n + u];
      g[f * nz + 1 + N + j] += 0.5 * h * r * (a + b);
    }
  }
  /* the switch times: the table points 1..N and the brake */
  for (int p = 1; p <= N + 1; ++p) {
    const double tp = p <= N ? pr->x[p] : q->control.t_brake;
    const ocp_switch *s = NULL;
    for (int i = 0; i < tr->nsw && !s; ++i)
      if (fabs(tr->sw[i].t - tp) <= 1e-12 * fmax(1.0, tp)) s = &tr->sw[i];
    if (!s) continue;
    const double *y = tr->y + (size_t)n * s->k;
    c->m = tr->m[s->seg_before];
    pneu_circuit_rhs(c, s->t, y, fm);
    c->m = tr->m[s->seg_after];
    pneu_circuit_rhs(c, s->t, y, fp);
    for (int f = 0; f < OCP_NF; ++f) {
      double dH = 0.0;
      const double *l = cs->lam + ((size_t)s->k * OCP_NF + f) * n;
      for (int i = 0; i < n; ++i) dH += l[i] * (fm[i] - fp[i]);
      /* t0 moves every point and the brake; h_j the points after it and the brake */
      g[f * nz] += tau * dH;
      for (int jj = 0; jj < N; ++jj)
        if (p >= jj + 2) g[f * nz + 1 + jj] += tau * dH;
    }
  }
  c->m = saved;
  free(fm);
}
