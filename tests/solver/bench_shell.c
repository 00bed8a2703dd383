/* bench_shell.c: cost of one shell element evaluation (not a test; run by
 * pipeline/bench.d/shell).
 *
 * One curved, stretched and bent 4-node element (a patch of a cylinder of
 * radius 10 mm, 1 mm x 1 mm, h 0.39 mm, displaced by a stretch of 15 % and
 * a bending field) is evaluated EVALUATIONS times: energy + forces +
 * tangent, and energy + forces only (the line search's call), with
 * neo-Hookean (E 1 MPa, nu 0.49) and Lee-Sacks (c0 0.1, c1 2, c2 0.3 MPa,
 * k 10 MPa) through solver/material.c, 2 and 3 Gauss points through the
 * thickness.  The EAS parameter is warm-started as in the solver (the stored
 * value from the previous call).  Printed: microseconds per evaluation,
 * median of REPEATS runs, one thread.
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#include "material.h"
#include "shell.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#define REPEATS 5
#define EVALUATIONS 20000

static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static int compare_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static int material_callback(const void *context, const double C[6], double *W, double S[6],
                             double D[36])
{
    return fin_material_evaluate(context, C, W, S, D);
}

/* Element geometry: a cylinder patch (axis y, radius 10 mm). */
static void element(double X[12], double D[12], double q[24])
{
    const double xi[4] = {-0.5, 0.5, 0.5, -0.5}, yi[4] = {-0.5, -0.5, 0.5, 0.5}, R = 10.0;
    for (int a = 0; a < 4; a++) {
        double th = xi[a] / R;
        X[3 * a] = R * sin(th), X[3 * a + 1] = yi[a], X[3 * a + 2] = R * (cos(th) - 1.0);
        D[3 * a] = sin(th), D[3 * a + 1] = 0.0, D[3 * a + 2] = cos(th);
        q[3 * a] = 0.15 * X[3 * a];
        q[3 * a + 1] = 0.1 * X[3 * a + 1];
        q[3 * a + 2] = 0.2 * X[3 * a] * X[3 * a + 1];
        q[12 + 3 * a] = 0.05 * yi[a];
        q[12 + 3 * a + 1] = -0.03 * xi[a];
        q[12 + 3 * a + 2] = -0.08;
    }
}

static double time_evaluations(const fin_shell_section *section, int tangent)
{
    double X[12], D[12], q[24], f[24], K[576], energy, alpha = 0.0, runs[REPEATS];
    element(X, D, q);
    for (int r = 0; r < REPEATS; r++) {
        double t0 = now();
        for (int i = 0; i < EVALUATIONS; i++)
            if (fin_shell_quad_evaluate(section, X, D, q, &alpha, &energy, f, tangent ? K : NULL,
                                        NULL) != 0) {
                fprintf(stderr, "bench shell: element evaluation failed\n");
                exit(1);
            }
        runs[r] = (now() - t0) / EVALUATIONS;
    }
    qsort(runs, REPEATS, sizeof *runs, compare_double);
    return 1e6 * runs[REPEATS / 2];
}

int main(void)
{
    fin_material neo = {.model = FIN_MATERIAL_NEO_HOOKEAN};
    double E = 1.0, nu = 0.49;
    neo.mu = E / (2 * (1 + nu));
    neo.lambda = E * nu / ((1 + nu) * (1 - 2 * nu));
    fin_material lee = {.model = FIN_MATERIAL_LEE_SACKS, .c0 = 0.1, .c1 = 2.0, .c2 = 0.3, .k = 10.0};
    const fin_material *materials[2] = {&neo, &lee};
    const char *names[2] = {"neo-Hookean", "Lee-Sacks"};
    printf("shell element evaluation, microseconds per call, median of %d x %d calls, one thread\n",
           REPEATS, EVALUATIONS);
    printf("%-12s %9s %12s %12s\n", "material", "z-points", "f+K (us)", "f only (us)");
    for (int m = 0; m < 2; m++)
        for (int nz = 2; nz <= 3; nz++) {
            fin_shell_section section = {0.39, 0.0, nz, material_callback, materials[m]};
            double with_k = time_evaluations(&section, 1), f_only = time_evaluations(&section, 0);
            printf("%-12s %9d %12.2f %12.2f\n", names[m], nz, with_k, f_only);
        }
    return 0;
}
