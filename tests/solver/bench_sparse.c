/* bench_sparse.c: timing of the sparse assembly and direct solvers on a
 * shell-sized system (not a test; run by pipeline/bench.d/sparse).
 *
 * A structured grid of NX x NY nodes with 6 dofs per node and 4-node quad
 * blocks (the pattern of a 6-dof quad shell mesh); the left edge is pinned.
 * Element matrices: kron(L4, A) + 1e-3 I with L4 the bilinear quad's
 * Laplacian-like stiffness and A a fixed SPD 6 x 6 coupling (SPD system), or
 * that plus a small skew part (unsymmetric: follower pressure).  Timed:
 * pattern creation, serial and OpenMP-atomic assembly, and for CHOLMOD
 * (symmetric) and UMFPACK (unsymmetric, and the SPD one) the symbolic
 * analysis, the numeric factorization and one solve; then CHOLMOD's AMD,
 * METIS and NESDIS orderings, CHOLMOD with 1 and 2 BLAS threads and with
 * relaxed supernodes (nrelax), and UMFPACK's AMD against METIS ordering,
 * called directly.  Each figure is the median of
 * REPEATS runs.  Usage: bench_sparse [nodes_per_side] (default 100: 60000 dofs).
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#include "log.h"
#include "sparse.h"

#include <cholmod.h>
#include <umfpack.h>

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define REPEATS 5

void openblas_set_num_threads(int threads);
#define DOFS 6
#define BLOCK (4 * DOFS)

static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* CPU time of this thread: BLAS runs single-threaded, so this is the compute
 * time even when the machine is shared (wall times are printed as well). */
static double cpu_now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static int compare_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double median(double *v, int n)
{
    qsort(v, (size_t)n, sizeof *v, compare_double);
    return v[n / 2];
}

/* Element matrix (row-major BLOCK x BLOCK). */
static void element_matrix(double *K, int unsymmetric)
{
    static const double L4[4][4] = {{4, -1, -2, -1}, {-1, 4, -1, -2}, {-2, -1, 4, -1},
                                    {-1, -2, -1, 4}};
    double A[DOFS][DOFS];
    for (int i = 0; i < DOFS; i++)
        for (int j = 0; j < DOFS; j++)
            A[i][j] = (i == j ? 2.0 : 0.0) + 0.3 / (1.0 + i + j);
    for (int a = 0; a < 4; a++)
        for (int i = 0; i < DOFS; i++)
            for (int b = 0; b < 4; b++)
                for (int j = 0; j < DOFS; j++) {
                    int r = a * DOFS + i, c = b * DOFS + j;
                    double v = L4[a][b] / 6.0 * A[i][j] + (r == c ? 1e-3 : 0.0);
                    if (unsymmetric)
                        v += 0.05 * (double)((r * 7 + c * 3) % 5 - 2) * (r < c ? 1.0 : -1.0);
                    K[r * BLOCK + c] = v;
                }
}

int main(int argc, char **argv)
{
    int side = argc > 1 ? atoi(argv[1]) : 100;
    if (side < 3 || side > 2000) {
        fprintf(stderr, "usage: bench_sparse [nodes_per_side >= 3]\n");
        return 2;
    }
    fin_log_init("bench_sparse");
    size_t n_nodes = (size_t)side * (size_t)side, n_blocks = (size_t)(side - 1) * (size_t)(side - 1);
    int64_t *node_eq = malloc(n_nodes * sizeof *node_eq);
    int64_t *offsets = malloc((n_blocks + 1) * sizeof *offsets);
    int64_t *eq = malloc(n_blocks * BLOCK * sizeof *eq);
    double *b = NULL, *x = NULL, Ks[BLOCK * BLOCK], Ku[BLOCK * BLOCK];
    int64_t next = 0;
    for (int j = 0; j < side; j++)
        for (int i = 0; i < side; i++)
            node_eq[j * side + i] = i == 0 ? -1 : (next += DOFS) - DOFS;
    size_t n = (size_t)next;
    offsets[0] = 0;
    size_t e = 0;
    for (int j = 0; j + 1 < side; j++)
        for (int i = 0; i + 1 < side; i++, e++) {
            int nodes[4] = {j * side + i, j * side + i + 1, (j + 1) * side + i + 1,
                            (j + 1) * side + i};
            for (int a = 0; a < 4; a++)
                for (int d = 0; d < DOFS; d++)
                    eq[e * BLOCK + (size_t)(a * DOFS + d)] =
                        node_eq[nodes[a]] < 0 ? -1 : node_eq[nodes[a]] + d;
            offsets[e + 1] = offsets[e] + BLOCK;
        }
    element_matrix(Ks, 0);
    element_matrix(Ku, 1);
    b = malloc(n * sizeof *b);
    x = malloc(n * sizeof *x);
    for (size_t i = 0; i < n; i++)
        b[i] = sin(0.001 * (double)i) + 1.0;

    double t_pattern[REPEATS], t_serial[REPEATS], t_atomic[REPEATS];
    fin_sparse *S = NULL, *U = NULL;
    for (int r = 0; r < REPEATS; r++) {
        fin_sparse_destroy(&S);
        double t0 = now();
        if (fin_sparse_create(n, n_blocks, offsets, eq, &S) != FIN_OK)
            return 1;
        t_pattern[r] = now() - t0;
        t0 = now();
        for (size_t k = 0; k < n_blocks; k++)
            fin_sparse_add(S, BLOCK, eq + k * BLOCK, Ks);
        t_serial[r] = now() - t0;
        fin_sparse_zero(S);
        t0 = now();
#pragma omp parallel for schedule(static)
        for (size_t k = 0; k < n_blocks; k++)
            fin_sparse_add_atomic(S, BLOCK, eq + k * BLOCK, Ks);
        t_atomic[r] = now() - t0;
    }
    if (fin_sparse_create(n, n_blocks, offsets, eq, &U) != FIN_OK)
        return 1;
    for (size_t k = 0; k < n_blocks; k++)
        fin_sparse_add(U, BLOCK, eq + k * BLOCK, Ku);
    size_t nnz = (size_t)S->colptr[n];
    printf("sparse benchmark: %d x %d nodes, %zu equations, %zu blocks, nnz %zu, median of %d\n",
           side, side, n, n_blocks, nnz, REPEATS);
    printf("  pattern %.4f s, serial assembly %.4f s, OpenMP atomic assembly %.4f s\n",
           median(t_pattern, REPEATS), median(t_serial, REPEATS), median(t_atomic, REPEATS));

    struct {
        const char *label;
        enum fin_solver_kind kind;
        fin_sparse *A;
        int symmetric;
    } cases[3] = {{"CHOLMOD (SPD)", FIN_SOLVER_AUTO, S, 1},
                  {"UMFPACK (SPD)", FIN_SOLVER_UMFPACK, S, 1},
                  {"UMFPACK (unsymmetric)", FIN_SOLVER_AUTO, U, 0}};
    for (int c = 0; c < 3; c++) {
        double ts[REPEATS], tf[REPEATS], tv[REPEATS], tf2[REPEATS], res = 0.0;
        for (int r = 0; r < REPEATS; r++) {
            fin_linear_solver *solver = NULL;
            if (fin_linear_solver_create(cases[c].kind, &solver) != FIN_OK ||
                fin_linear_solver_factor(solver, cases[c].A, cases[c].symmetric) != FIN_OK ||
                fin_linear_solver_solve(solver, b, x) != FIN_OK)
                return 1;
            const fin_solver_stats *st = fin_linear_solver_stats(solver);
            ts[r] = st->seconds_symbolic;
            tf[r] = st->seconds_factor;
            tv[r] = st->seconds_solve;
            /* refactorization with the kept symbolic analysis */
            if (fin_linear_solver_factor(solver, cases[c].A, cases[c].symmetric) != FIN_OK)
                return 1;
            tf2[r] = st->seconds_factor - tf[r];
            if (r == 0) {
                double *y = malloc(n * sizeof *y), rmax = 0.0, bmax = 0.0;
                fin_sparse_multiply(cases[c].A, x, y);
                for (size_t i = 0; i < n; i++) {
                    rmax = fmax(rmax, fabs(y[i] - b[i]));
                    bmax = fmax(bmax, fabs(b[i]));
                }
                res = rmax / bmax;
                free(y);
                printf("  %-22s method %s", cases[c].label, st->last_method);
            }
            fin_linear_solver_destroy(&solver);
        }
        printf(": symbolic %.4f s, numeric %.4f s (again %.4f s), solve %.4f s, residual %.1e\n",
               median(ts, REPEATS), median(tf, REPEATS), median(tf2, REPEATS),
               median(tv, REPEATS), res);
    }

    /* orderings, CHOLMOD and UMFPACK called directly; thread CPU times */
    {
        cholmod_common cc;
        cholmod_l_start(&cc);
        cc.print = 0;
        cc.supernodal = CHOLMOD_SUPERNODAL;
        cholmod_sparse view;
        memset(&view, 0, sizeof view);
        view.nrow = view.ncol = n;
        view.nzmax = nnz;
        view.p = S->colptr;
        view.i = S->rowind;
        view.x = S->values;
        view.stype = -1;
        view.itype = CHOLMOD_LONG;
        view.xtype = CHOLMOD_REAL;
        view.dtype = CHOLMOD_DOUBLE;
        view.sorted = view.packed = 1;
        const int methods[3] = {CHOLMOD_AMD, CHOLMOD_METIS, CHOLMOD_NESDIS};
        const char *mnames[3] = {"AMD", "METIS", "NESDIS"};
        for (int o = 0; o < 4; o++) {
            double ts[REPEATS], tf[REPEATS], lnz = 0.0, fl = 0.0;
            for (int r = 0; r < REPEATS; r++) {
                if (o < 3) {
                    cc.nmethods = 1;
                    cc.method[0].ordering = methods[o];
                } else {
                    cc.nmethods = 0; /* CHOLMOD's default choice */
                }
                double t0 = cpu_now();
                cholmod_factor *L = cholmod_l_analyze(&view, &cc);
                ts[r] = cpu_now() - t0;
                lnz = cc.lnz;
                fl = cc.fl;
                cholmod_l_factorize(&view, L, &cc); /* first: allocates the numeric factor */
                t0 = cpu_now();
                cholmod_l_factorize(&view, L, &cc);
                tf[r] = cpu_now() - t0;
                cholmod_l_free_factor(&L, &cc);
            }
            printf("  CHOLMOD ordering %-7s: CPU symbolic %.4f s, refactor %.4f s, nnz(L) %.4g, "
                   "flops %.3g (%.2f GFlop/s)\n", o < 3 ? mnames[o] : "default",
                   median(ts, REPEATS), median(tf, REPEATS), lnz, fl,
                   1e-9 * fl / median(tf, REPEATS));
        }
        /* BLAS threads (wall time: the second thread's CPU time is not this
         * thread's) and supernodal relaxation (nrelax/zrelax: larger
         * supernodes, more flops, faster BLAS), AMD ordering. */
        const struct { int threads; size_t nrelax[3]; double zrelax[3]; } variants[] = {
            {1, {4, 16, 48}, {0.8, 0.1, 0.05}}, /* CHOLMOD's defaults */
            {2, {4, 16, 48}, {0.8, 0.1, 0.05}},
            {1, {8, 32, 64}, {0.8, 0.1, 0.05}},
            {1, {16, 48, 128}, {0.8, 0.1, 0.05}},
            {1, {16, 48, 128}, {0.8, 0.2, 0.1}},
            {2, {16, 48, 128}, {0.8, 0.2, 0.1}},
            {1, {24, 64, 192}, {0.8, 0.2, 0.1}},
            {1, {32, 96, 256}, {0.9, 0.3, 0.15}},
        };
        for (size_t v = 0; v < sizeof variants / sizeof variants[0]; v++) {
            double tw[REPEATS], tc[REPEATS], lnz = 0.0;
            for (int k = 0; k < 3; k++) {
                cc.nrelax[k] = variants[v].nrelax[k];
                cc.zrelax[k] = variants[v].zrelax[k];
            }
            cc.nmethods = 1;
            cc.method[0].ordering = CHOLMOD_AMD;
            cholmod_factor *L = cholmod_l_analyze(&view, &cc);
            lnz = (double)L->xsize;
            openblas_set_num_threads(variants[v].threads);
            cholmod_l_factorize(&view, L, &cc);
            for (int r = 0; r < REPEATS; r++) {
                double t0 = now(), c0 = cpu_now();
                cholmod_l_factorize(&view, L, &cc);
                tw[r] = now() - t0;
                tc[r] = cpu_now() - c0;
            }
            openblas_set_num_threads(1);
            cholmod_l_free_factor(&L, &cc);
            printf("  CHOLMOD AMD %d BLAS thread(s), nrelax %zu/%zu/%zu: refactor wall %.4f s, "
                   "thread CPU %.4f s, nnz(L) %.4g\n", variants[v].threads, variants[v].nrelax[0],
                   variants[v].nrelax[1], variants[v].nrelax[2], median(tw, REPEATS),
                   median(tc, REPEATS), lnz);
        }
        cholmod_l_finish(&cc);
    }
    const int orderings[2] = {UMFPACK_ORDERING_AMD, UMFPACK_ORDERING_METIS};
    const char *names[2] = {"AMD", "METIS"};
    for (int o = 0; o < 2; o++) {
        double control[UMFPACK_CONTROL], info[UMFPACK_INFO], ts[REPEATS], tf[REPEATS];
        umfpack_dl_defaults(control);
        control[UMFPACK_ORDERING] = orderings[o];
        double lu_nnz = 0.0, used = -1.0, flops = 0.0;
        for (int r = 0; r < REPEATS; r++) {
            void *sym = NULL, *num = NULL;
            double t0 = cpu_now();
            umfpack_dl_symbolic((SuiteSparse_long)n, (SuiteSparse_long)n,
                                (const SuiteSparse_long *)U->colptr,
                                (const SuiteSparse_long *)U->rowind, U->values, &sym, control,
                                info);
            ts[r] = cpu_now() - t0;
            t0 = cpu_now();
            umfpack_dl_numeric((const SuiteSparse_long *)U->colptr,
                               (const SuiteSparse_long *)U->rowind, U->values, sym, &num, control,
                               info);
            tf[r] = cpu_now() - t0;
            used = info[UMFPACK_ORDERING_USED];
            lu_nnz = info[UMFPACK_LNZ] + info[UMFPACK_UNZ];
            flops = info[UMFPACK_FLOPS];
            umfpack_dl_free_numeric(&num);
            umfpack_dl_free_symbolic(&sym);
        }
        printf("  UMFPACK ordering %-5s (used %s): CPU symbolic %.4f s, numeric %.4f s, "
               "nnz(L+U) %.4g, flops %.3g\n", names[o],
               used == UMFPACK_ORDERING_METIS ? "METIS" : "AMD", median(ts, REPEATS),
               median(tf, REPEATS), lu_nnz, flops);
    }
    fin_sparse_destroy(&S);
    fin_sparse_destroy(&U);
    free(node_eq);
    free(offsets);
    free(eq);
    free(b);
    free(x);
    return 0;
}
