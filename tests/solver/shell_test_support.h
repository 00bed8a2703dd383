/* shell_test_support.h: small inline materials and helpers for the solver tests
 * (independent of solver/material.c, so the element tests stand alone).
 *
 * SVK: W = lambda/2 (tr E)^2 + mu E:E; compressible neo-Hookean (FEBio form):
 * W = mu/2 (I1 - 3) - mu ln J + lambda/2 (ln J)^2,
 * S = mu (I - C^-1) + lambda ln J C^-1,
 * D = lambda C^-1 (x) C^-1 + 2 (mu - lambda ln J) C^-1 (.) C^-1.
 */
#ifndef SHELL_TEST_SUPPORT_H
#define SHELL_TEST_SUPPORT_H

#include <math.h>
#include <string.h>

typedef struct test_lame {
    double lambda, mu; /* MPa */
} test_lame;

static const int test_vi[6] = {0, 1, 2, 0, 1, 0};
static const int test_vj[6] = {0, 1, 2, 1, 2, 2};

static int test_svk(const void *context, const double C[6], double *W, double S[6], double D[36])
{
    const test_lame *m = context;
    double E[6] = {0.5 * (C[0] - 1.0), 0.5 * (C[1] - 1.0), 0.5 * (C[2] - 1.0), 0.5 * C[3],
                   0.5 * C[4], 0.5 * C[5]};
    double tr = E[0] + E[1] + E[2];
    if (W)
        *W = 0.5 * m->lambda * tr * tr +
             m->mu * (E[0] * E[0] + E[1] * E[1] + E[2] * E[2] +
                      2.0 * (E[3] * E[3] + E[4] * E[4] + E[5] * E[5]));
    if (S)
        for (int p = 0; p < 6; p++)
            S[p] = (p < 3 ? m->lambda * tr : 0.0) + 2.0 * m->mu * E[p];
    if (D) {
        memset(D, 0, 36 * sizeof *D);
        for (int p = 0; p < 3; p++)
            for (int q = 0; q < 3; q++)
                D[6 * p + q] = m->lambda + (p == q ? 2.0 * m->mu : 0.0);
        for (int p = 3; p < 6; p++)
            D[6 * p + p] = m->mu;
    }
    return 0;
}

static int test_neo_hookean(const void *context, const double C[6], double *W, double S[6],
                            double D[36])
{
    const test_lame *m = context;
    double c[3][3];
    for (int p = 0; p < 6; p++)
        c[test_vi[p]][test_vj[p]] = c[test_vj[p]][test_vi[p]] = C[p];
    double det = c[0][0] * (c[1][1] * c[2][2] - c[1][2] * c[2][1]) -
                 c[0][1] * (c[1][0] * c[2][2] - c[1][2] * c[2][0]) +
                 c[0][2] * (c[1][0] * c[2][1] - c[1][1] * c[2][0]);
    if (!(det > 0.0))
        return 6;
    double ci[3][3];
    ci[0][0] = (c[1][1] * c[2][2] - c[1][2] * c[2][1]) / det;
    ci[0][1] = (c[0][2] * c[2][1] - c[0][1] * c[2][2]) / det;
    ci[0][2] = (c[0][1] * c[1][2] - c[0][2] * c[1][1]) / det;
    ci[1][1] = (c[0][0] * c[2][2] - c[0][2] * c[2][0]) / det;
    ci[1][2] = (c[0][2] * c[1][0] - c[0][0] * c[1][2]) / det;
    ci[2][2] = (c[0][0] * c[1][1] - c[0][1] * c[1][0]) / det;
    ci[1][0] = ci[0][1];
    ci[2][0] = ci[0][2];
    ci[2][1] = ci[1][2];
    double lnJ = 0.5 * log(det);
    if (W)
        *W = 0.5 * m->mu * (C[0] + C[1] + C[2] - 3.0) - m->mu * lnJ +
             0.5 * m->lambda * lnJ * lnJ;
    if (S)
        for (int p = 0; p < 6; p++) {
            int i = test_vi[p], j = test_vj[p];
            S[p] = m->mu * ((i == j ? 1.0 : 0.0) - ci[i][j]) + m->lambda * lnJ * ci[i][j];
        }
    if (D)
        for (int p = 0; p < 6; p++)
            for (int q = 0; q < 6; q++) {
                int i = test_vi[p], j = test_vj[p], k = test_vi[q], l = test_vj[q];
                D[6 * p + q] = m->lambda * ci[i][j] * ci[k][l] +
                               (m->mu - m->lambda * lnJ) * (ci[i][k] * ci[j][l] + ci[i][l] * ci[j][k]);
            }
    return 0;
}

/* Lame constants from E, nu. */
static inline test_lame test_lame_from(double youngs, double poisson)
{
    test_lame m;
    m.mu = youngs / (2.0 * (1.0 + poisson));
    m.lambda = youngs * poisson / ((1.0 + poisson) * (1.0 - 2.0 * poisson));
    return m;
}

/* Dense solve A x = b (n x n row-major, destroyed), partial pivoting; 0 if ok. */
static inline int test_dense_solve(int n, double *A, double *b)
{
    for (int k = 0; k < n; k++) {
        int p = k;
        for (int i = k + 1; i < n; i++)
            if (fabs(A[n * i + k]) > fabs(A[n * p + k]))
                p = i;
        if (A[n * p + k] == 0.0)
            return 1;
        if (p != k) {
            for (int j = 0; j < n; j++) {
                double t = A[n * k + j];
                A[n * k + j] = A[n * p + j];
                A[n * p + j] = t;
            }
            double t = b[k];
            b[k] = b[p];
            b[p] = t;
        }
        for (int i = k + 1; i < n; i++) {
            double f = A[n * i + k] / A[n * k + k];
            if (f == 0.0)
                continue;
            for (int j = k; j < n; j++)
                A[n * i + j] -= f * A[n * k + j];
            b[i] -= f * b[k];
        }
    }
    for (int k = n - 1; k >= 0; k--) {
        double s = b[k];
        for (int j = k + 1; j < n; j++)
            s -= A[n * k + j] * b[j];
        b[k] = s / A[n * k + k];
    }
    return 0;
}

#endif
