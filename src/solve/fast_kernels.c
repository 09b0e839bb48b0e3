/* Optimised serial vector, dense matrix and dense LU kernels for SUNDIALS, see fast_kernels.h. */
#include "solve/fast_kernels.h"

#include <math.h>
#include <string.h>

#include <sundials/sundials_config.h>
#include <sunlinsol/sunlinsol_dense.h>

/* The layouts used below (N_Vector and SUNMatrix ops tables, SUNLinearSolverContent_Dense) are
 * those of SUNDIALS 6.4; CMake builds this file only for 6.4.x (PNEU_FAST_KERNELS). */
#if SUNDIALS_VERSION_MAJOR != 6 || SUNDIALS_VERSION_MINOR != 4
#error "src/solve/fast_kernels.c is written for SUNDIALS 6.4; configure with -DPNEU_FAST_KERNELS=OFF"
#endif

/* ---- serial vector ------------------------------------------------------------------------ */

#define LEN_(v) NV_LENGTH_S(v)
#define DAT_(v) NV_DATA_S(v)

/* z = a x + b y with the special cases of N_VLinearSum_Serial (c (x - y) rather than
 * c x - c y, ...), so that results are the same to the last bit. */
static void v_linearsum(sunrealtype a, N_Vector x, sunrealtype b, N_Vector y, N_Vector z) {
  const sunindextype n = LEN_(x);
  const sunrealtype *xd = DAT_(x), *yd = DAT_(y);
  sunrealtype *zd = DAT_(z);
  sunindextype i;
  if ((b == 1.0 && z == y) || (a == 1.0 && z == x)) { /* axpy */
    const sunrealtype c = (b == 1.0 && z == y) ? a : b;
    const sunrealtype *v = (b == 1.0 && z == y) ? xd : yd;
    if (c == 1.0)
      for (i = 0; i < n; ++i) zd[i] += v[i];
    else if (c == -1.0)
      for (i = 0; i < n; ++i) zd[i] -= v[i];
    else
      for (i = 0; i < n; ++i) zd[i] += c * v[i];
  } else if (a == 1.0 && b == 1.0) {
    for (i = 0; i < n; ++i) zd[i] = xd[i] + yd[i];
  } else if (a == 1.0 && b == -1.0) {
    for (i = 0; i < n; ++i) zd[i] = xd[i] - yd[i];
  } else if (a == -1.0 && b == 1.0) {
    for (i = 0; i < n; ++i) zd[i] = yd[i] - xd[i];
  } else if (a == 1.0) {
    for (i = 0; i < n; ++i) zd[i] = b * yd[i] + xd[i];
  } else if (b == 1.0) {
    for (i = 0; i < n; ++i) zd[i] = a * xd[i] + yd[i];
  } else if (a == -1.0) {
    for (i = 0; i < n; ++i) zd[i] = b * yd[i] - xd[i];
  } else if (b == -1.0) {
    for (i = 0; i < n; ++i) zd[i] = a * xd[i] - yd[i];
  } else if (a == b) {
    for (i = 0; i < n; ++i) zd[i] = a * (xd[i] + yd[i]);
  } else if (a == -b) {
    for (i = 0; i < n; ++i) zd[i] = a * (xd[i] - yd[i]);
  } else {
    for (i = 0; i < n; ++i) zd[i] = a * xd[i] + b * yd[i];
  }
}

static void v_const(sunrealtype c, N_Vector z) {
  const sunindextype n = LEN_(z);
  sunrealtype *zd = DAT_(z);
  for (sunindextype i = 0; i < n; ++i) zd[i] = c;
}

static void v_prod(N_Vector x, N_Vector y, N_Vector z) {
  const sunindextype n = LEN_(x);
  const sunrealtype *xd = DAT_(x), *yd = DAT_(y);
  sunrealtype *zd = DAT_(z);
  for (sunindextype i = 0; i < n; ++i) zd[i] = xd[i] * yd[i];
}

static void v_div(N_Vector x, N_Vector y, N_Vector z) {
  const sunindextype n = LEN_(x);
  const sunrealtype *xd = DAT_(x), *yd = DAT_(y);
  sunrealtype *zd = DAT_(z);
  for (sunindextype i = 0; i < n; ++i) zd[i] = xd[i] / yd[i];
}

static void v_scale(sunrealtype c, N_Vector x, N_Vector z) {
  const sunindextype n = LEN_(x);
  const sunrealtype *xd = DAT_(x);
  sunrealtype *zd = DAT_(z);
  for (sunindextype i = 0; i < n; ++i) zd[i] = c * xd[i];
}

static void v_abs(N_Vector x, N_Vector z) {
  const sunindextype n = LEN_(x);
  const sunrealtype *xd = DAT_(x);
  sunrealtype *zd = DAT_(z);
  for (sunindextype i = 0; i < n; ++i) zd[i] = fabs(xd[i]);
}

static void v_inv(N_Vector x, N_Vector z) {
  const sunindextype n = LEN_(x);
  const sunrealtype *xd = DAT_(x);
  sunrealtype *zd = DAT_(z);
  for (sunindextype i = 0; i < n; ++i) zd[i] = 1.0 / xd[i];
}

static void v_addconst(N_Vector x, sunrealtype b, N_Vector z) {
  const sunindextype n = LEN_(x);
  const sunrealtype *xd = DAT_(x);
  sunrealtype *zd = DAT_(z);
  for (sunindextype i = 0; i < n; ++i) zd[i] = xd[i] + b;
}

static sunrealtype v_dotprod(N_Vector x, N_Vector y) {
  const sunindextype n = LEN_(x);
  const sunrealtype *xd = DAT_(x), *yd = DAT_(y);
  sunrealtype s = 0.0;
  for (sunindextype i = 0; i < n; ++i) s += xd[i] * yd[i];
  return s;
}

static sunrealtype v_maxnorm(N_Vector x) {
  const sunindextype n = LEN_(x);
  const sunrealtype *xd = DAT_(x);
  sunrealtype m = 0.0;
  for (sunindextype i = 0; i < n; ++i)
    if (fabs(xd[i]) > m) m = fabs(xd[i]);
  return m;
}

static sunrealtype v_wsqrsum(N_Vector x, N_Vector w) {
  const sunindextype n = LEN_(x);
  const sunrealtype *xd = DAT_(x), *wd = DAT_(w);
  sunrealtype s = 0.0;
  for (sunindextype i = 0; i < n; ++i) {
    const sunrealtype p = xd[i] * wd[i];
    s += p * p;
  }
  return s;
}

static sunrealtype v_wsqrsummask(N_Vector x, N_Vector w, N_Vector id) {
  const sunindextype n = LEN_(x);
  const sunrealtype *xd = DAT_(x), *wd = DAT_(w), *idd = DAT_(id);
  sunrealtype s = 0.0;
  for (sunindextype i = 0; i < n; ++i)
    if (idd[i] > 0.0) {
      const sunrealtype p = xd[i] * wd[i];
      s += p * p;
    }
  return s;
}

static sunrealtype v_wrmsnorm(N_Vector x, N_Vector w) {
  return sqrt(v_wsqrsum(x, w) / (sunrealtype)LEN_(x));
}

static sunrealtype v_wrmsnormmask(N_Vector x, N_Vector w, N_Vector id) {
  return sqrt(v_wsqrsummask(x, w, id) / (sunrealtype)LEN_(x));
}

static sunrealtype v_wl2norm(N_Vector x, N_Vector w) { return sqrt(v_wsqrsum(x, w)); }

static sunrealtype v_min(N_Vector x) {
  const sunindextype n = LEN_(x);
  const sunrealtype *xd = DAT_(x);
  sunrealtype m = xd[0];
  for (sunindextype i = 1; i < n; ++i)
    if (xd[i] < m) m = xd[i];
  return m;
}

static sunrealtype v_l1norm(N_Vector x) {
  const sunindextype n = LEN_(x);
  const sunrealtype *xd = DAT_(x);
  sunrealtype s = 0.0;
  for (sunindextype i = 0; i < n; ++i) s += fabs(xd[i]);
  return s;
}

static void v_compare(sunrealtype c, N_Vector x, N_Vector z) {
  const sunindextype n = LEN_(x);
  const sunrealtype *xd = DAT_(x);
  sunrealtype *zd = DAT_(z);
  for (sunindextype i = 0; i < n; ++i) zd[i] = fabs(xd[i]) >= c ? 1.0 : 0.0;
}

static sunbooleantype v_invtest(N_Vector x, N_Vector z) {
  const sunindextype n = LEN_(x);
  const sunrealtype *xd = DAT_(x);
  sunrealtype *zd = DAT_(z);
  sunbooleantype ok = SUNTRUE;
  for (sunindextype i = 0; i < n; ++i) {
    if (xd[i] == 0.0)
      ok = SUNFALSE;
    else
      zd[i] = 1.0 / xd[i];
  }
  return ok;
}

static int v_linearcombination(int nvec, sunrealtype *c, N_Vector *X, N_Vector z) {
  const sunindextype n = LEN_(z);
  sunrealtype *zd = DAT_(z);
  if (nvec < 1) return -1;
  for (sunindextype j = 0; j < n; ++j) { /* every read of element j precedes its write */
    sunrealtype s = c[0] * DAT_(X[0])[j];
    for (int i = 1; i < nvec; ++i) s += c[i] * DAT_(X[i])[j];
    zd[j] = s;
  }
  return 0;
}

static int v_scaleaddmulti(int nvec, sunrealtype *a, N_Vector x, N_Vector *Y, N_Vector *Z) {
  const sunindextype n = LEN_(x);
  const sunrealtype *xd = DAT_(x);
  if (nvec < 1) return -1;
  for (int i = 0; i < nvec; ++i) {
    const sunrealtype *yd = DAT_(Y[i]);
    sunrealtype *zd = DAT_(Z[i]);
    const sunrealtype ai = a[i];
    for (sunindextype j = 0; j < n; ++j) zd[j] = ai * xd[j] + yd[j];
  }
  return 0;
}

static int v_dotprodmulti(int nvec, N_Vector x, N_Vector *Y, sunrealtype *d) {
  if (nvec < 1) return -1;
  for (int i = 0; i < nvec; ++i) d[i] = v_dotprod(x, Y[i]);
  return 0;
}

static int v_linearsumvectorarray(int nvec, sunrealtype a, N_Vector *X, sunrealtype b, N_Vector *Y,
                                  N_Vector *Z) {
  if (nvec < 1) return -1;
  for (int i = 0; i < nvec; ++i) v_linearsum(a, X[i], b, Y[i], Z[i]);
  return 0;
}

static int v_scalevectorarray(int nvec, sunrealtype *c, N_Vector *X, N_Vector *Z) {
  if (nvec < 1) return -1;
  for (int i = 0; i < nvec; ++i) v_scale(c[i], X[i], Z[i]);
  return 0;
}

static int v_constvectorarray(int nvec, sunrealtype c, N_Vector *Z) {
  if (nvec < 1) return -1;
  for (int i = 0; i < nvec; ++i) v_const(c, Z[i]);
  return 0;
}

static int v_wrmsnormvectorarray(int nvec, N_Vector *X, N_Vector *W, sunrealtype *nrm) {
  if (nvec < 1) return -1;
  for (int i = 0; i < nvec; ++i) nrm[i] = v_wrmsnorm(X[i], W[i]);
  return 0;
}

void pneu_fast_nvector(N_Vector v) {
  N_Vector_Ops o = v->ops;
  o->nvlinearsum = v_linearsum;
  o->nvconst = v_const;
  o->nvprod = v_prod;
  o->nvdiv = v_div;
  o->nvscale = v_scale;
  o->nvabs = v_abs;
  o->nvinv = v_inv;
  o->nvaddconst = v_addconst;
  o->nvdotprod = v_dotprod;
  o->nvmaxnorm = v_maxnorm;
  o->nvwrmsnorm = v_wrmsnorm;
  o->nvwrmsnormmask = v_wrmsnormmask;
  o->nvmin = v_min;
  o->nvwl2norm = v_wl2norm;
  o->nvl1norm = v_l1norm;
  o->nvcompare = v_compare;
  o->nvinvtest = v_invtest;
  o->nvlinearcombination = v_linearcombination;
  o->nvscaleaddmulti = v_scaleaddmulti;
  o->nvdotprodmulti = v_dotprodmulti;
  o->nvlinearsumvectorarray = v_linearsumvectorarray;
  o->nvscalevectorarray = v_scalevectorarray;
  o->nvconstvectorarray = v_constvectorarray;
  o->nvwrmsnormvectorarray = v_wrmsnormvectorarray;
  o->nvdotprodlocal = v_dotprod;
  o->nvmaxnormlocal = v_maxnorm;
  o->nvminlocal = v_min;
  o->nvl1normlocal = v_l1norm;
  o->nvinvtestlocal = v_invtest;
  o->nvwsqrsumlocal = v_wsqrsum;
  o->nvwsqrsummasklocal = v_wsqrsummask;
}

/* ---- dense matrix (column-major, SM_COLS_D) ----------------------------------------------- */

static int m_zero(SUNMatrix A) {
  memset(SM_DATA_D(A), 0, (size_t)SM_LDATA_D(A) * sizeof(sunrealtype));
  return SUNMAT_SUCCESS;
}

static int m_copy(SUNMatrix A, SUNMatrix B) {
  if (SM_ROWS_D(A) != SM_ROWS_D(B) || SM_COLUMNS_D(A) != SM_COLUMNS_D(B)) return SUNMAT_ILL_INPUT;
  memcpy(SM_DATA_D(B), SM_DATA_D(A), (size_t)SM_LDATA_D(A) * sizeof(sunrealtype));
  return SUNMAT_SUCCESS;
}

static int m_scaleaddi(sunrealtype c, SUNMatrix A) { /* A = c A + I */
  const sunindextype m = SM_ROWS_D(A), n = SM_COLUMNS_D(A);
  sunrealtype *d = SM_DATA_D(A);
  for (sunindextype k = 0; k < m * n; ++k) d[k] *= c;
  for (sunindextype j = 0; j < n && j < m; ++j) d[j * m + j] += 1.0;
  return SUNMAT_SUCCESS;
}

static int m_matvec(SUNMatrix A, N_Vector x, N_Vector y) {
  const sunindextype m = SM_ROWS_D(A), n = SM_COLUMNS_D(A);
  const sunrealtype *xd = NV_DATA_S(x);
  sunrealtype *yd = NV_DATA_S(y);
  if (xd == yd) return SUNMAT_ILL_INPUT;
  for (sunindextype i = 0; i < m; ++i) yd[i] = 0.0;
  for (sunindextype j = 0; j < n; ++j) {
    const sunrealtype *col = SM_COLUMN_D(A, j), xj = xd[j];
    for (sunindextype i = 0; i < m; ++i) yd[i] += col[i] * xj;
  }
  return SUNMAT_SUCCESS;
}

static SUNMatrix m_clone(SUNMatrix A) {
  SUNMatrix B = SUNDenseMatrix(SM_ROWS_D(A), SM_COLUMNS_D(A), A->sunctx);
  if (B) pneu_fast_dense_matrix(B);
  return B;
}

void pneu_fast_dense_matrix(SUNMatrix A) {
  A->ops->zero = m_zero;
  A->ops->copy = m_copy;
  A->ops->scaleaddi = m_scaleaddi;
  A->ops->matvec = m_matvec;
  A->ops->clone = m_clone;
}

/* ---- dense LU with partial pivoting (the algorithm of SUNDlsMat_denseGETRF/GETRS) --------- */

#define LS_CONTENT_(S) ((SUNLinearSolverContent_Dense)(S)->content)

static int ls_setup(SUNLinearSolver S, SUNMatrix A) {
  SUNLinearSolverContent_Dense ct = LS_CONTENT_(S);
  const sunindextype n = SM_COLUMNS_D(A);
  if (SM_ROWS_D(A) != n) {
    ct->last_flag = SUNLS_ILL_INPUT;
    return SUNLS_ILL_INPUT;
  }
  sunrealtype **a = SM_COLS_D(A);
  sunindextype *p = ct->pivots;
  for (sunindextype k = 0; k < n; ++k) {
    sunrealtype *ck = a[k];
    sunindextype l = k;
    for (sunindextype i = k + 1; i < n; ++i)
      if (fabs(ck[i]) > fabs(ck[l])) l = i;
    p[k] = l;
    if (ck[l] == 0.0) {
      ct->last_flag = k + 1;
      return SUNLS_LUFACT_FAIL;
    }
    if (l != k)
      for (sunindextype j = 0; j < n; ++j) {
        const sunrealtype t = a[j][l];
        a[j][l] = a[j][k];
        a[j][k] = t;
      }
    const sunrealtype mult = 1.0 / ck[k];
    for (sunindextype i = k + 1; i < n; ++i) ck[i] *= mult;
    for (sunindextype j = k + 1; j < n; ++j) {
      sunrealtype *cj = a[j];
      const sunrealtype akj = cj[k];
      if (akj != 0.0)
        for (sunindextype i = k + 1; i < n; ++i) cj[i] -= akj * ck[i];
    }
  }
  /* Only ls_solve reads the factors: keep 1/U_kk on the diagonal, so that the back substitution
   * multiplies (a division's latency is on the critical path of the substitution). */
  for (sunindextype k = 0; k < n; ++k) a[k][k] = 1.0 / a[k][k];
  ct->last_flag = 0;
  return SUNLS_SUCCESS;
}

static int ls_solve(SUNLinearSolver S, SUNMatrix A, N_Vector x, N_Vector b, sunrealtype tol) {
  (void)tol;
  SUNLinearSolverContent_Dense ct = LS_CONTENT_(S);
  const sunindextype n = SM_COLUMNS_D(A);
  sunrealtype **a = SM_COLS_D(A);
  const sunindextype *p = ct->pivots;
  sunrealtype *xd = NV_DATA_S(x);
  const sunrealtype *bd = NV_DATA_S(b);
  if (xd != bd) memcpy(xd, bd, (size_t)n * sizeof *xd);
  for (sunindextype k = 0; k < n; ++k) {
    const sunindextype pk = p[k];
    if (pk != k) {
      const sunrealtype t = xd[k];
      xd[k] = xd[pk];
      xd[pk] = t;
    }
  }
  for (sunindextype k = 0; k < n - 1; ++k) { /* L y = P b, unit diagonal */
    const sunrealtype *ck = a[k], xk = xd[k];
    for (sunindextype i = k + 1; i < n; ++i) xd[i] -= ck[i] * xk;
  }
  for (sunindextype k = n - 1; k >= 0; --k) { /* U x = y, diagonal stored inverted */
    const sunrealtype *ck = a[k];
    xd[k] *= ck[k];
    const sunrealtype xk = xd[k];
    for (sunindextype i = 0; i < k; ++i) xd[i] -= ck[i] * xk;
  }
  ct->last_flag = SUNLS_SUCCESS;
  return SUNLS_SUCCESS;
}

void pneu_fast_dense_solver(SUNLinearSolver LS) {
  LS->ops->setup = ls_setup;
  LS->ops->solve = ls_solve;
}
