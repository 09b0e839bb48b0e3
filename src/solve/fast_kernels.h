/*
 * Optimised kernels for SUNDIALS' serial vector, dense matrix and dense linear solver (private to
 * src/solve; SUNDIALS types stay in this folder).
 *
 * Why: the distribution's SUNDIALS 6.4.1 libraries (Debian bookworm) are compiled without
 * optimisation (-O0: every local spilled to the stack), and for a system of 7-20 states the
 * integrator's time goes to these small kernels, not to the model. SUNDIALS calls every vector,
 * matrix and linear solver operation through the object's operation table, so the tables of the
 * objects pneudrive creates are pointed at the functions below, compiled with the project's
 * flags. Clones inherit the table (N_VClone copies the ops; the matrix clone is redirected).
 * Semantics are those of the SUNDIALS serial/dense implementations (same results up to
 * rounding: the dense LU uses the same partial-pivoting algorithm).
 */
#ifndef PNEU_SOLVE_FAST_KERNELS_H
#define PNEU_SOLVE_FAST_KERNELS_H

#include <nvector/nvector_serial.h>
#include <sundials/sundials_linearsolver.h>
#include <sunmatrix/sunmatrix_dense.h>

/** Point the operations of a serial vector (and so of its future clones) at the kernels. */
void pneu_fast_nvector(N_Vector v);

/** Point the operations of a dense matrix (and of its clones) at the kernels. */
void pneu_fast_dense_matrix(SUNMatrix A);

/** Point setup (LU factorisation) and solve of a SUNLinSol_Dense solver at the kernels. */
void pneu_fast_dense_solver(SUNLinearSolver LS);

#endif
