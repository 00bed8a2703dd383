/* sparse.h: sparse matrices with a fixed pattern, assembled from element
 * blocks, and direct solves with SuiteSparse.
 *
 * The pattern (compressed sparse column, both triangles stored) is built once
 * from the element dof lists; assembly adds element matrices into it
 * (thread-safe with fin_sparse_add_atomic for OpenMP element loops).
 * Equation numbers < 0 are constrained dofs and are skipped.
 * The solver uses CHOLMOD (supernodal Cholesky) when told the matrix is
 * symmetric and positive definite, and falls back to UMFPACK (LU) when CHOLMOD
 * reports "not positive definite" or when the matrix is unsymmetric
 * (follower pressure, contact).  The symbolic analysis is kept across
 * factorizations with the same pattern.
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#ifndef FIN_SPARSE_H
#define FIN_SPARSE_H

#include <stddef.h>
#include <stdint.h>

typedef struct fin_sparse {
    size_t n;          /* rows = columns */
    int64_t *colptr;   /* n+1 */
    int64_t *rowind;   /* nnz, sorted within each column */
    double *values;    /* nnz */
} fin_sparse;

/**
 * Build the pattern: block e couples the equations eq[block_offsets[e] ..
 * block_offsets[e+1]-1] (entries < 0 ignored) with each other.
 */
int fin_sparse_create(size_t n, size_t n_blocks, const int64_t *block_offsets, const int64_t *eq,
                      fin_sparse **out);
void fin_sparse_destroy(fin_sparse **matrix);
void fin_sparse_zero(fin_sparse *matrix);
/** Add the m x m row-major block @p K at equations @p eq (entries < 0 skipped). Not thread-safe. */
int fin_sparse_add(fin_sparse *matrix, size_t m, const int64_t *eq, const double *K);
/** The same with atomic adds, for OpenMP assembly loops. */
int fin_sparse_add_atomic(fin_sparse *matrix, size_t m, const int64_t *eq, const double *K);
/** y = A x. */
void fin_sparse_multiply(const fin_sparse *matrix, const double *x, double *y);
/** max |A - A^T| / max |A| (0 for a symmetric matrix). */
double fin_sparse_asymmetry(const fin_sparse *matrix);

enum fin_solver_kind {
    FIN_SOLVER_AUTO = 0,     /* CHOLMOD if symmetric, falling back to UMFPACK */
    FIN_SOLVER_CHOLMOD,
    FIN_SOLVER_UMFPACK
};

typedef struct fin_solver_stats {
    long factorizations;
    long symbolic_analyses;
    long solves;
    double seconds_symbolic;
    double seconds_factor;
    double seconds_solve;
    const char *last_method; /* "cholmod" or "umfpack" */
} fin_solver_stats;

typedef struct fin_linear_solver fin_linear_solver;

int fin_linear_solver_create(enum fin_solver_kind kind, fin_linear_solver **out);
void fin_linear_solver_destroy(fin_linear_solver **solver);
/**
 * Factor @p matrix (symmetric = 1 if the caller knows it is symmetric).
 * Singular matrices give FIN_ERR_NUMERIC with a message naming the equation
 * (when the library tells it).
 */
int fin_linear_solver_factor(fin_linear_solver *solver, const fin_sparse *matrix, int symmetric);
/** Solve A x = b with the last factorization (x and b may not alias). */
int fin_linear_solver_solve(fin_linear_solver *solver, const double *b, double *x);
const fin_solver_stats *fin_linear_solver_stats(const fin_linear_solver *solver);

#endif /* FIN_SPARSE_H */
