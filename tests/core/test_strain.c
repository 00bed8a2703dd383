/* test_strain.c: in-plane Green-Lagrange strain (core/strain.h).
 *
 * Homogeneous deformations x = F X of a flat, distorted mesh in a tilted
 * plane (tangent basis t1, t2): the in-plane strain is E = (Ft^T Ft - I)/2,
 * Ft = F [t1 t2], whatever the cell shapes, at the centre, at every Gauss
 * point and at the nodes; checked to 1e-12 (rounding only).
 * Inflation of a faceted sphere x = lambda X: every facet is scaled by
 * lambda, so cell values are (lambda^2 - 1)/2 exactly (no discretization
 * error at all: the facets are what is being strained), and the nodal values
 * too, because each facet's isotropic tensor is rotated, not projected, into
 * the node's tangent plane (1e-12, rounding).  A curved mapping with an
 * analytic answer is the non-uniform stretch of a cylinder below.
 */
#include "log.h"
#include "mesh.h"
#include "strain.h"
#include "test.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

static uint64_t rng = 77;
static double uniform(void) { return test_uniform(&rng); }

static const double T1[3] = {0.6, 0.0, 0.8}, T2[3] = {0.0, 1.0, 0.0}; /* tilted plane, orthonormal */

/* n x n grid in the plane spanned by T1, T2, interior nodes jittered by 30 % of the spacing. */
static fin_mesh *distorted_plane(int n, int quads)
{
    fin_mesh *m = NULL;
    fin_mesh_create(&m);
    double *xyz = malloc(3 * (size_t)(n * n) * sizeof *xyz);
    for (int j = 0; j < n; j++)
        for (int i = 0; i < n; i++) {
            double u = i, v = j;
            if (i > 0 && j > 0 && i < n - 1 && j < n - 1)
                u += 0.3 * (uniform() - 0.5), v += 0.3 * (uniform() - 0.5);
            for (int k = 0; k < 3; k++)
                xyz[3 * (j * n + i) + k] = 1.0 + u * T1[k] + v * T2[k];
        }
    fin_mesh_set_points(m, (size_t)(n * n), xyz);
    free(xyz);
    test_grid_cells(m, n, quads);
    return m;
}

/* Expected principal values of (Ft^T Ft - I)/2. */
static void expected(const double F[9], double *e1, double *e2, double *ratio)
{
    double a[3], b[3];
    for (int i = 0; i < 3; i++) {
        a[i] = F[3 * i] * T1[0] + F[3 * i + 1] * T1[1] + F[3 * i + 2] * T1[2];
        b[i] = F[3 * i] * T2[0] + F[3 * i + 1] * T2[1] + F[3 * i + 2] * T2[2];
    }
    double c11 = a[0] * a[0] + a[1] * a[1] + a[2] * a[2], c22 = b[0] * b[0] + b[1] * b[1] + b[2] * b[2];
    double c12 = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    double e11 = 0.5 * (c11 - 1), e22 = 0.5 * (c22 - 1), e12 = 0.5 * c12;
    double m = 0.5 * (e11 + e22), r = sqrt(0.25 * (e11 - e22) * (e11 - e22) + e12 * e12);
    *e1 = m + r;
    *e2 = m - r;
    *ratio = sqrt(c11 * c22 - c12 * c12);
}

/* F = R (in-plane map in the T1, T2 basis) plus a rotation R about a skew axis. */
static void make_F(double f11, double f12, double f21, double f22, double angle, double F[9])
{
    /* in-plane part G = f11 T1 T1^T + f12 T1 T2^T + f21 T2 T1^T + f22 T2 T2^T + N N^T */
    double N[3] = {T1[1] * T2[2] - T1[2] * T2[1], T1[2] * T2[0] - T1[0] * T2[2], T1[0] * T2[1] - T1[1] * T2[0]};
    double G[9];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            G[3 * i + j] = f11 * T1[i] * T1[j] + f12 * T1[i] * T2[j] + f21 * T2[i] * T1[j] + f22 * T2[i] * T2[j] +
                           N[i] * N[j];
    double ax[3] = {1 / sqrt(3.0), 1 / sqrt(3.0), 1 / sqrt(3.0)}, c = cos(angle), s = sin(angle);
    double R[9];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            double cross = 0;
            if (i == 0 && j == 1) cross = -ax[2];
            if (i == 0 && j == 2) cross = ax[1];
            if (i == 1 && j == 0) cross = ax[2];
            if (i == 1 && j == 2) cross = -ax[0];
            if (i == 2 && j == 0) cross = -ax[1];
            if (i == 2 && j == 1) cross = ax[0];
            R[3 * i + j] = (i == j ? c : 0) + s * cross + (1 - c) * ax[i] * ax[j];
        }
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            F[3 * i + j] = R[3 * i] * G[j] + R[3 * i + 1] * G[3 + j] + R[3 * i + 2] * G[6 + j];
}

static void check_homogeneous(int quads, const double F[9], const char *what)
{
    fin_mesh *m = distorted_plane(7, quads);
    double *x = malloc(3 * m->n_points * sizeof *x);
    for (size_t p = 0; p < m->n_points; p++)
        for (int i = 0; i < 3; i++)
            x[3 * p + i] = 5.0 + F[3 * i] * m->points[3 * p] + F[3 * i + 1] * m->points[3 * p + 1] +
                           F[3 * i + 2] * m->points[3 * p + 2];
    int status = fin_strain_mesh(m, x);
    free(x);
    double e1, e2, ratio;
    expected(F, &e1, &e2, &ratio);
    if (status != FIN_OK) {
        fin_mesh_destroy(&m);
        TEST_CHECK(0, "%s: fin_strain_mesh failed: %s", what, fin_last_error());
    }
    fin_array *cE1 = fin_mesh_cell_array(m, "E1"), *cE2 = fin_mesh_cell_array(m, "E2");
    fin_array *cG = fin_mesh_cell_array(m, "E1_gauss"), *cR = fin_mesh_cell_array(m, "area_ratio");
    fin_array *pE1 = fin_mesh_point_array(m, "E1"), *pE2 = fin_mesh_point_array(m, "E2");
    int bad = 0;
    for (size_t c = 0; c < m->n_cells && !bad; c++) {
        bad |= fabs(cE1->reals[c] - e1) > 1e-12 || fabs(cE2->reals[c] - e2) > 1e-12 ||
               fabs(cR->reals[c] - ratio) > 1e-12;
        for (int g = 0; g < 4; g++)
            bad |= fabs(cG->reals[4 * c + (size_t)g] - e1) > 1e-12;
        if (bad)
            test_fail_at(__FILE__, __LINE__, "%s: cell %zu: E1 %.15g E2 %.15g ratio %.15g, expected %.15g %.15g %.15g",
                         what, c, cE1->reals[c], cE2->reals[c], cR->reals[c], e1, e2, ratio);
    }
    for (size_t p = 0; p < m->n_points && !bad; p++)
        if (fabs(pE1->reals[p] - e1) > 1e-12 || fabs(pE2->reals[p] - e2) > 1e-12) {
            test_fail_at(__FILE__, __LINE__, "%s: node %zu: E1 %.15g E2 %.15g, expected %.15g %.15g", what, p,
                         pE1->reals[p], pE2->reals[p], e1, e2);
            bad = 1;
        }
    fin_mesh_destroy(&m);
}

static void test_strain_homogeneous(void)
{
    double F[9];
    for (int quads = 0; quads < 2 && !test_failed(); quads++) {
        make_F(1.3, 0, 0, 1, 0.7, F); /* uniaxial 1.3 along T1, then rotated */
        check_homogeneous(quads, F, "uniaxial");
        make_F(1.2, 0, 0, 1.2, 0, F);
        check_homogeneous(quads, F, "equibiaxial");
        make_F(1, 0.4, 0, 1, 2.0, F); /* simple shear gamma = 0.4 */
        check_homogeneous(quads, F, "simple shear");
        make_F(1, 0, 0, 1, M_PI, F); /* rigid half turn: normal flips, strain 0 */
        check_homogeneous(quads, F, "rigid rotation");
        make_F(0.8, 0.1, -0.2, 1.1, 1.0, F); /* general */
        check_homogeneous(quads, F, "general");
    }
    /* closed forms for the record: uniaxial E1 = (1.3^2 - 1)/2, shear E1 = g/2 sqrt(1 + g^2/4) + g^2/4 */
    double e1, e2, r;
    make_F(1.3, 0, 0, 1, 0.7, F);
    expected(F, &e1, &e2, &r);
    TEST_CLOSE(e1, 0.345, 1e-14, 0, "(1.69 - 1)/2");
    TEST_CLOSE(e2, 0.0, 1e-14, 0, "uniaxial E2");
    make_F(1, 0.4, 0, 1, 2.0, F);
    expected(F, &e1, &e2, &r);
    TEST_CLOSE(e1, 0.2 * sqrt(1.04) + 0.04, 1e-14, 0, "simple shear closed form");
}

static void test_strain_direction_and_single_cell(void)
{
    const double X[12] = {0, 0, 0, 2, 0, 0, 2.3, 1, 0, -0.1, 1.2, 0};
    double x[12];
    for (int i = 0; i < 4; i++)
        x[3 * i] = 1.5 * X[3 * i], x[3 * i + 1] = X[3 * i + 1], x[3 * i + 2] = 0.0;
    fin_surface_strain s;
    TEST_OK(fin_strain_at(4, X, x, 0.3, -0.6, &s));
    TEST_CLOSE(s.E1, 0.625, 1e-13, 0, "stretch 1.5 in x: (2.25 - 1)/2");
    TEST_CLOSE(fabs(s.direction1[0]), 1.0, 1e-12, 0, "E1 direction is x");
    TEST_CLOSE(s.area_ratio, 1.5, 1e-13, 0, "area ratio");
    TEST_OK(fin_strain_at(3, X, x, 0.2, 0.2, &s));
    TEST_CLOSE(s.E2, 0.0, 1e-13, 0, "triangle E2");
}

/* Bilinear map of 4 points at (xi, eta) in [-1, 1]^2. */
static void bilinear(const double *x, double xi, double eta, double *out)
{
    double N[4] = {(1 - xi) * (1 - eta) / 4, (1 + xi) * (1 - eta) / 4, (1 + xi) * (1 + eta) / 4,
                   (1 - xi) * (1 + eta) / 4};
    for (int k = 0; k < 3; k++)
        out[k] = N[0] * x[k] + N[1] * x[3 + k] + N[2] * x[6 + k] + N[3] * x[9 + k];
}

/*
 * Non-homogeneous deformation of one quad (random current corners, warped):
 * at a Gauss point, E1 and E2 are the extremes over directions of the strain
 * (|dx|^2 / |dX|^2 - 1) / 2, with dX, dx from central differences of the
 * bilinear maps (h = 1e-5: error ~h^2 = 1e-10) and the directions sampled
 * every 0.05 degree (the extreme of a quadratic form in the angle is missed
 * by at most ~(E1 - E2) dtheta^2 / 2 ~ 4e-7 (E1 - E2)): tolerance 1e-6.
 */
static void test_strain_gauss_points_by_directions(void)
{
    for (int trial = 0; trial < 20; trial++) {
        double X[12] = {0, 0, 0, 2, 0.1, 0, 2.2, 1.7, 0, -0.2, 1.5, 0}, x[12];
        for (int i = 0; i < 12; i++)
            x[i] = 1.2 * X[i] + 0.4 * (uniform() - 0.5);
        double g = 0.57735026918962576, xi = trial % 2 ? g : -g, eta = trial % 4 < 2 ? g : -g;
        fin_surface_strain s;
        TEST_OK(fin_strain_at(4, X, x, xi, eta, &s));
        double best = -INFINITY, worst = INFINITY, h = 1e-5;
        for (int a = 0; a < 3600; a++) {
            double th = M_PI * a / 3600, d[2] = {cos(th), sin(th)};
            double Xp[3], Xm[3], xp[3], xm[3], dX[3], dx[3];
            bilinear(X, xi + h * d[0], eta + h * d[1], Xp);
            bilinear(X, xi - h * d[0], eta - h * d[1], Xm);
            bilinear(x, xi + h * d[0], eta + h * d[1], xp);
            bilinear(x, xi - h * d[0], eta - h * d[1], xm);
            for (int k = 0; k < 3; k++)
                dX[k] = (Xp[k] - Xm[k]) / (2 * h), dx[k] = (xp[k] - xm[k]) / (2 * h);
            double e = 0.5 * ((dx[0] * dx[0] + dx[1] * dx[1] + dx[2] * dx[2]) /
                                  (dX[0] * dX[0] + dX[1] * dX[1] + dX[2] * dX[2]) -
                              1);
            best = fmax(best, e);
            worst = fmin(worst, e);
        }
        TEST_CLOSE(s.E1, best, 1e-6, 0, "max over sampled directions (finite differences)");
        TEST_CLOSE(s.E2, worst, 1e-6, 0, "min over sampled directions (finite differences)");
    }
}

static fin_mesh *sphere(double r, int nlat, int nlon) { return test_uv_sphere(r, nlat, nlon, 0, 1); }

static void test_strain_inflated_sphere(void)
{
    const double lambda = 1.25, expect = 0.5 * (lambda * lambda - 1);
    fin_mesh *m = sphere(12.0, 40, 80);
    double *x = malloc(3 * m->n_points * sizeof *x);
    for (size_t i = 0; i < 3 * m->n_points; i++)
        x[i] = lambda * m->points[i];
    int status = fin_strain_mesh(m, x);
    free(x);
    TEST_OK(status);
    fin_array *cE1 = fin_mesh_cell_array(m, "E1"), *cE2 = fin_mesh_cell_array(m, "E2");
    fin_array *pE1 = fin_mesh_point_array(m, "E1"), *pE2 = fin_mesh_point_array(m, "E2");
    double worst = 0;
    for (size_t c = 0; c < m->n_cells; c++) {
        TEST_CLOSE(cE1->reals[c], expect, 1e-12, 0, "every facet scaled by lambda: exact");
        TEST_CLOSE(cE2->reals[c], expect, 1e-12, 0, "isotropic");
    }
    for (size_t p = 0; p < m->n_points; p++) {
        worst = fmax(worst, fabs(pE1->reals[p] - expect));
        TEST_CLOSE(pE1->reals[p], expect, 1e-12, 0, "facet tensors rotated into the node plane: exact");
        TEST_CLOSE(pE2->reals[p], expect, 1e-12, 0, "facet tensors rotated into the node plane: exact");
    }
    fin_mesh_destroy(&m);
    if (fin_log_verbosity() > 0)
        printf("sphere: worst nodal relative error %.3g\n", worst / expect);
}

/*
 * Open cylinder R = 5, 48 x 10 quads, stretched by lambda_t = 1.2 around and
 * lambda_z = 0.9 along the axis.  Its quads are planar rectangles whose hoop
 * chords scale by lambda_t and axial edges by lambda_z, so E1 = (1.44 - 1)/2
 * = 0.22 (hoop) and E2 = (0.81 - 1)/2 = -0.095 (axial) in every cell, and at
 * every node (the rotation from a cell's plane to a node's plane is about
 * the axis, taking hoop to hoop): exact to rounding, 1e-12.
 */
static void test_strain_stretched_cylinder(void)
{
    const int nt = 48, nz = 11;
    const double R = 5, lt = 1.2, lz = 0.9;
    fin_mesh *m = NULL;
    TEST_OK(fin_mesh_create(&m));
    double *X = malloc(3 * (size_t)(nt * nz) * sizeof *X), *x = malloc(3 * (size_t)(nt * nz) * sizeof *x);
    for (int j = 0; j < nz; j++)
        for (int i = 0; i < nt; i++) {
            double th = 2 * M_PI * i / nt, z = 0.7 * j;
            double *P = X + 3 * (j * nt + i), *p = x + 3 * (j * nt + i);
            P[0] = R * cos(th), P[1] = R * sin(th), P[2] = z;
            p[0] = lt * P[0], p[1] = lt * P[1], p[2] = lz * z;
        }
    TEST_OK(fin_mesh_set_points(m, (size_t)(nt * nz), X));
    for (int j = 0; j + 1 < nz; j++)
        for (int i = 0; i < nt; i++) {
            int64_t a = j * nt + i, b = j * nt + (i + 1) % nt, q[4] = {a, b, b + nt, a + nt};
            TEST_OK(fin_mesh_add_cell(m, FIN_CELL_QUAD, 4, q));
        }
    int status = fin_strain_mesh(m, x);
    free(X);
    free(x);
    TEST_OK(status);
    fin_array *cE1 = fin_mesh_cell_array(m, "E1"), *cE2 = fin_mesh_cell_array(m, "E2");
    fin_array *pE1 = fin_mesh_point_array(m, "E1"), *pE2 = fin_mesh_point_array(m, "E2");
    fin_array *pD2 = fin_mesh_point_array(m, "E2_direction");
    for (size_t c = 0; c < m->n_cells; c++) {
        TEST_CLOSE(cE1->reals[c], 0.22, 1e-12, 0, "hoop strain, planar rectangles: exact");
        TEST_CLOSE(cE2->reals[c], -0.095, 1e-12, 0, "axial strain: exact");
    }
    for (size_t p = 0; p < m->n_points; p++) {
        TEST_CLOSE(pE1->reals[p], 0.22, 1e-12, 0, "nodal hoop strain: rotation about the axis, exact");
        TEST_CLOSE(pE2->reals[p], -0.095, 1e-12, 0, "nodal axial strain");
        TEST_CLOSE(fabs(pD2->reals[3 * p + 2]), 1.0, 1e-12, 0, "E2 direction is the axis");
    }
    fin_mesh_destroy(&m);
}

static void test_strain_bad_cells(void)
{
    fin_mesh *m = distorted_plane(4, 1);
    double *x = malloc(3 * m->n_points * sizeof *x);
    memcpy(x, m->points, 3 * m->n_points * sizeof *x);
    fin_log_capture(1);
    x[3 * 5 + 1] = NAN;
    int s1 = fin_strain_mesh(m, x);
    char m1[256];
    snprintf(m1, sizeof m1, "%s", fin_last_error());
    memcpy(x, m->points, 3 * m->n_points * sizeof *x);
    /* collapse cell 4 (nodes 5, 6, 10, 9) onto node 5 */
    for (int k = 0; k < 3; k++)
        x[3 * 6 + k] = x[3 * 10 + k] = x[3 * 9 + k] = x[3 * 5 + k];
    int s2 = fin_strain_mesh(m, x);
    char m2[256];
    snprintf(m2, sizeof m2, "%s", fin_last_error());
    memcpy(x, m->points, 3 * m->n_points * sizeof *x);
    /* bow-tie: swap nodes 10 and 9 of the current configuration */
    for (int k = 0; k < 3; k++) {
        double t = x[3 * 10 + k];
        x[3 * 10 + k] = x[3 * 9 + k];
        x[3 * 9 + k] = t;
    }
    int s3 = fin_strain_mesh(m, x);
    char m3[256];
    snprintf(m3, sizeof m3, "%s", fin_last_error());
    const fin_array *folded = fin_mesh_cell_array(m, "folded");
    int flagged_gauss = 0;
    for (size_t c = 0; folded && c < m->n_cells; c++)
        flagged_gauss += folded->ints[c] == 2;
    /* the same bow-tie in the reference: refused */
    for (int k = 0; k < 3; k++) {
        double t = m->points[3 * 10 + k];
        m->points[3 * 10 + k] = m->points[3 * 9 + k];
        m->points[3 * 9 + k] = t;
    }
    memcpy(x, m->points, 3 * m->n_points * sizeof *x);
    int s4 = fin_strain_mesh(m, x);
    char m4[256];
    snprintf(m4, sizeof m4, "%s", fin_last_error());
    fin_log_capture(0);
    free(x);
    fin_mesh_destroy(&m);
    TEST_CHECK(s1 != FIN_OK && strstr(m1, "point 5"), "NaN named: %s", m1);
    TEST_CHECK(s2 != FIN_OK && strstr(m2, "cell"), "collapsed cell named: %s", m2);
    /* a current bow-tie is written and flagged 2 (folded at a Gauss point) */
    TEST_CHECK(s3 == FIN_OK, "current bow-tie written (flagged): %s", m3);
    TEST_CHECK(flagged_gauss >= 1, "the current bow-tie flagged 2 in cell array folded (%d cells)", flagged_gauss);
    TEST_CHECK(s4 != FIN_OK && strstr(m4, "reference") && strstr(m4, "bow-tie"), "reference bow-tie refused: %s",
               m4);
}

static void test_strain_allocation_torture(void)
{
    fin_mesh *m = distorted_plane(4, 0);
    double *x = malloc(3 * m->n_points * sizeof *x);
    for (size_t i = 0; i < 3 * m->n_points; i++)
        x[i] = 1.1 * m->points[i];
    int succeeded = 0;
    fin_log_capture(1);
    for (long n = 0; n < 100 && !succeeded; n++) {
        long before = fin_alloc_live_blocks();
        fin_mesh *copy = NULL;
        TEST_OK(fin_mesh_copy(m, &copy));
        fin_alloc_fail_after(n, 0);
        int status = fin_strain_mesh(copy, x);
        fin_alloc_fail_after(-1, 0);
        succeeded = status == FIN_OK;
        TEST_CHECK(status == FIN_OK || status == FIN_ERR_MEMORY, "allocation %ld: status %d", n, status);
        /* arrays added before the failure stay with the mesh (freed with it); nothing else may stay */
        fin_mesh_destroy(&copy);
        TEST_CHECK(fin_alloc_live_blocks() == before, "leak after failing allocation %ld", n);
    }
    fin_log_capture(0);
    free(x);
    fin_mesh_destroy(&m);
    TEST_CHECK(succeeded, "completes once allocations succeed");
}

/* A dart: the unit square with corner (1, 1) moved to (s, s).  det J of this planar
 * bilinear map is s + (s - 1)(xi + eta)/2 (corners 1, s, 2s - 1, s): for s = 0.45 the
 * corner (1, 1) is folded (-0.1) but every Gauss point has det J >= 0.45 - 0.55 g =
 * 0.13 > 0 (g = 1/sqrt 3), so the cell is flagged 1; for s = 0.2 the Gauss point
 * (g, g) has 0.2 - 0.8 g = -0.26: flagged 2 (both written: the metric is defined).  At the centre F = [g1 g2][G1 G2]^-1
 * = [[1 + s, s - 1], [s - 1, 1 + s]] / 2, symmetric with eigenvalues 1 and s, so
 * E1 = 0 and E2 = (s^2 - 1)/2 exactly (to rounding, 1e-14). */
static int dart_strain(double s, fin_mesh **out)
{
    fin_mesh *m = NULL;
    int status = fin_mesh_create(&m);
    double X[12] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
    int64_t ids[4] = {0, 1, 2, 3};
    if (!status)
        status = fin_mesh_set_points(m, 4, X);
    if (!status)
        status = fin_mesh_add_cell(m, FIN_CELL_QUAD, 4, ids);
    double x[12];
    memcpy(x, X, sizeof x);
    x[6] = x[7] = s;
    fin_log_capture(1);
    if (!status)
        status = fin_strain_mesh(m, x);
    fin_log_capture(0);
    *out = m;
    return status;
}

static void test_strain_corner_fold_flagged(void)
{
    fin_mesh *m = NULL;
    double s = 0.45;
    int status = dart_strain(s, &m);
    TEST_CHECK(status == FIN_OK, "dart s = 0.45 (folded at a corner only): %s", fin_last_error());
    const fin_array *folded = fin_mesh_cell_array(m, "folded"), *e1 = fin_mesh_cell_array(m, "E1"),
                    *e2 = fin_mesh_cell_array(m, "E2");
    TEST_CHECK(folded && folded->type == FIN_ARRAY_INT && e1 && e2, "cell arrays folded, E1, E2");
    TEST_CHECK(folded->ints[0] == 1, "the dart is flagged");
    TEST_CLOSE(e1->reals[0], 0.0, 1e-14, 1e-14, "E1 at the centre: closed form 0 (rounding)");
    TEST_CLOSE(e2->reals[0], 0.5 * (s * s - 1), 1e-14, 1e-14, "E2 at the centre: (s^2 - 1)/2 (rounding)");
    fin_mesh_destroy(&m);
    fin_clear_error();
    status = dart_strain(0.2, &m);
    TEST_CHECK(status == FIN_OK && fin_mesh_cell_array(m, "folded")->ints[0] == 2,
               "dart s = 0.2 (a Gauss point folded): written, flagged 2: %s", fin_last_error());
    fin_mesh_destroy(&m);
    fin_clear_error();
    status = dart_strain(0.7, &m); /* convex: not flagged */
    TEST_CHECK(status == FIN_OK && fin_mesh_cell_array(m, "folded")->ints[0] == 0, "s = 0.7 not flagged");
    fin_mesh_destroy(&m);
}

TEST_MAIN(TEST(test_strain_allocation_torture), TEST(test_strain_corner_fold_flagged), TEST(test_strain_homogeneous), TEST(test_strain_gauss_points_by_directions), TEST(test_strain_direction_and_single_cell),
          TEST(test_strain_inflated_sphere), TEST(test_strain_stretched_cylinder), TEST(test_strain_bad_cells))
