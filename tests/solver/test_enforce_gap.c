/* test_enforce_gap.c: the enforcement traction on one face against closed
 * forms and its tangent against finite differences. */
#include "bvh.h"
#include "enforce_gap.h"
#include "log.h"
#include "test.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* A target made of two large triangles in the plane z = height, tilted by
 * slope (z = height + slope*x); flip reverses the triangle orientation. */
typedef struct plane_target {
    double points[12];
    int64_t triangles[6];
    fin_bvh *bvh;
    fin_enforce_target target;
} plane_target;

static int plane_target_create(plane_target *t, double height, double slope, int flip, double radius)
{
    const double corners[4][2] = {{-50, -50}, {50, -50}, {50, 50}, {-50, 50}};
    for (int k = 0; k < 4; k++) {
        t->points[3 * k] = corners[k][0];
        t->points[3 * k + 1] = corners[k][1];
        t->points[3 * k + 2] = height + slope * corners[k][0];
    }
    const int64_t up[6] = {0, 1, 2, 0, 2, 3}, down[6] = {0, 2, 1, 0, 3, 2};
    memcpy(t->triangles, flip ? down : up, sizeof up);
    t->bvh = NULL;
    int status = fin_bvh_create(4, t->points, 2, t->triangles, &t->bvh);
    t->target.bvh = t->bvh;
    t->target.points = t->points;
    t->target.triangles = t->triangles;
    t->target.search_radius = radius;
    t->target.repulsive_only = 0;
    t->target.frozen = 0;
    t->target.gap_saturation = 0.0;
    t->target.start_share = 0.0;
    return status;
}

/* Two horizontal sheets z = z_up and z = z_down (two triangles each, as a closed
 * valve's target where two leaflets coapt). */
typedef struct sheets_target {
    double points[24];
    int64_t triangles[12];
    fin_bvh *bvh;
    fin_enforce_target target;
} sheets_target;

static int sheets_target_create(sheets_target *t, double z_up, double z_down)
{
    const double corners[4][2] = {{-50, -50}, {50, -50}, {50, 50}, {-50, 50}};
    for (int s = 0; s < 2; s++)
        for (int k = 0; k < 4; k++) {
            double *p = t->points + 3 * (4 * s + k);
            p[0] = corners[k][0];
            p[1] = corners[k][1];
            p[2] = s == 0 ? z_up : z_down;
        }
    const int64_t tri[12] = {0, 1, 2, 0, 2, 3, 4, 5, 6, 4, 6, 7};
    memcpy(t->triangles, tri, sizeof tri);
    t->bvh = NULL;
    int status = fin_bvh_create(8, t->points, 4, t->triangles, &t->bvh);
    memset(&t->target, 0, sizeof t->target);
    t->target.bvh = t->bvh;
    t->target.points = t->points;
    t->target.triangles = t->triangles;
    t->target.search_radius = 5.0;
    return status;
}

static const double flat_face[12] = {0, 0, 0, 2.0, 0.1, 0, 2.2, 1.7, 0, -0.1, 1.5, 0};

/* The largest |K - central differences of f| over the 12 x 12 entries at x (h = 1e-6:
 * truncation ~1e-12), and max |K| in *max_k; each perturbed evaluation starts from a
 * copy of the points' state (multipliers, and the hit triangles when frozen). */
static double tangent_fd_error(const fin_enforce_target *target, const double x[12], double penalty,
                               const fin_enforce_point points[4], const double K[144], double *max_k)
{
    const double h = 1e-6;
    double worst = 0.0;
    *max_k = 0.0;
    for (int i = 0; i < 144; i++)
        *max_k = fmax(*max_k, fabs(K[i]));
    for (int col = 0; col < 12; col++) {
        double xp[12], xm[12], fp[12], fm[12];
        memcpy(xp, x, sizeof xp);
        memcpy(xm, x, sizeof xm);
        xp[col] += h;
        xm[col] -= h;
        fin_enforce_point pp[4], pm[4];
        memcpy(pp, points, sizeof pp);
        memcpy(pm, points, sizeof pm);
        fin_enforce_face(target, xp, penalty, pp, fp, NULL);
        fin_enforce_face(target, xm, penalty, pm, fm, NULL);
        for (int row = 0; row < 12; row++)
            worst = fmax(worst, fabs(K[row * 12 + col] - (fp[row] - fm[row]) / (2 * h)));
    }
    return worst;
}

/* Tangent against central differences on @p trials warped faces (the flat face
 * moved by up to +-0.1 per coordinate, rand() seeded with @p seed) under the
 * tilted plane of @p t, multipliers 0.01 (q + 1) and starting gaps @p gap_start. */
static void check_tangent_trials(const plane_target *t, unsigned seed, int trials, double gap_start,
                                 const char *what)
{
    srand(seed);
    for (int trial = 0; trial < trials; trial++) {
        double x[12];
        for (int i = 0; i < 12; i++)
            x[i] = flat_face[i] + 0.2 * ((double)rand() / RAND_MAX - 0.5);
        fin_enforce_point points[4];
        memset(points, 0, sizeof points);
        for (int q = 0; q < 4; q++) {
            points[q].lambda = 0.01 * (q + 1);
            points[q].gap_start = gap_start;
        }
        double f[12], K[144];
        TEST_CHECK(fin_enforce_face(&t->target, x, 3.0, points, f, K) == 4, "all points hit");
        double max_k, worst = tangent_fd_error(&t->target, x, 3.0, points, K, &max_k);
        /* central differences, h = 1e-6: truncation ~1e-12, so 1e-6 of max |K| */
        TEST_CHECK(worst <= 1e-6 * max_k, "%s, trial %d: tangent vs central differences %.3g (max |K| %.3g)", what,
                   trial, worst, max_k);
    }
}

/* Area of the planar flat_face by the shoelace formula. */
static double flat_face_area(void)
{
    double area = 0.0;
    for (int a = 0; a < 4; a++) {
        int b = (a + 1) % 4;
        area += 0.5 * (flat_face[3 * a] * flat_face[3 * b + 1] - flat_face[3 * b] * flat_face[3 * a + 1]);
    }
    return area;
}

/* Flat face under a parallel plane at distance 0.7: g = 0.7 everywhere, the
 * total force is eps g A along +z (closed form). */
static void test_enforce_parallel_plane(void)
{
    plane_target t;
    TEST_OK(plane_target_create(&t, 0.7, 0.0, 0, 5.0));
    fin_enforce_point points[4] = {{0}};
    double f[12];
    int hits = fin_enforce_face(&t.target, flat_face, 2.0, points, f, NULL);
    TEST_CHECK(hits == 4, "4 hits expected, got %d", hits);
    double area = 0;
    for (int q = 0; q < 4; q++) {
        TEST_CLOSE(points[q].gap, 0.7, 1e-14, 0, "exact plane: gap is the distance (round-off)");
        area += points[q].weight_area;
    }
    double shoelace = flat_face_area();
    TEST_CLOSE(area, shoelace, 1e-13, 0, "2x2 Gauss integrates the bilinear area exactly");
    double total[3] = {0, 0, 0};
    for (int a = 0; a < 4; a++)
        for (int i = 0; i < 3; i++)
            total[i] += f[3 * a + i];
    TEST_CLOSE(total[2], 2.0 * 0.7 * shoelace, 1e-12, 0, "eps g A, exact");
    TEST_CLOSE(total[0], 0.0, 1e-13, 0, "no tangential force");
    /* a plane below: negative gap, force toward -z (repulsive side works too) */
    fin_bvh_destroy(&t.bvh);
    TEST_OK(plane_target_create(&t, -0.4, 0.0, 0, 5.0));
    fin_enforce_face(&t.target, flat_face, 2.0, points, f, NULL);
    TEST_CLOSE(points[0].gap, -0.4, 1e-14, 0, "target below: negative gap");
    /* tension off: the target behind the face (g < 0) pushes, the one in front does not pull */
    t.target.repulsive_only = 1;
    fin_enforce_face(&t.target, flat_face, 2.0, points, f, NULL);
    TEST_CHECK(f[2] < 0.0, "repulsive only: a target behind the face pushes it back (f_z = %g)", f[2]);
    fin_bvh_destroy(&t.bvh);
    TEST_OK(plane_target_create(&t, 0.4, 0.0, 0, 5.0));
    t.target.repulsive_only = 1;
    fin_enforce_face(&t.target, flat_face, 2.0, points, f, NULL);
    for (int i = 0; i < 12; i++)
        TEST_CHECK(f[i] == 0.0, "repulsive only: no attraction toward a target in front");
    fin_bvh_destroy(&t.bvh);
    /* beyond the search radius: nothing */
    TEST_OK(plane_target_create(&t, 6.0, 0.0, 0, 5.0));
    hits = fin_enforce_face(&t.target, flat_face, 2.0, points, f, NULL);
    TEST_CHECK(hits == 0 && f[2] == 0.0 && points[0].triangle == -1, "no hit beyond the radius");
    fin_bvh_destroy(&t.bvh);
}

/* The target's normal orientation must not matter. */
static void test_enforce_flipped_target(void)
{
    plane_target up, down;
    TEST_OK(plane_target_create(&up, 0.5, 0.3, 0, 5.0));
    TEST_OK(plane_target_create(&down, 0.5, 0.3, 1, 5.0));
    fin_enforce_point p1[4] = {{0}}, p2[4] = {{0}};
    double f1[12], f2[12], K1[144], K2[144];
    fin_enforce_face(&up.target, flat_face, 1.5, p1, f1, K1);
    fin_enforce_face(&down.target, flat_face, 1.5, p2, f2, K2);
    for (int i = 0; i < 12; i++)
        TEST_CLOSE(f1[i], f2[i], 1e-13, 1e-13, "same force with flipped target normals (round-off)");
    for (int i = 0; i < 144; i++)
        TEST_CLOSE(K1[i], K2[i], 1e-12, 1e-12, "same tangent with flipped target normals");
    fin_bvh_destroy(&up.bvh);
    fin_bvh_destroy(&down.bvh);
}

/* K = df/dx against central differences on a warped face and a tilted target,
 * with a nonzero multiplier (augmented Lagrangian). */
static void test_enforce_tangent_fd(void)
{
    plane_target t;
    TEST_OK(plane_target_create(&t, 0.8, 0.25, 0, 10.0));
    check_tangent_trials(&t, 7, 5, 0.0, "linear gap");
    fin_bvh_destroy(&t.bvh);
}

/* Saturated gap ([enforce] gap_saturation g_s): on the parallel plane at 0.7 the
 * total force is eps g_s tanh(0.7 / g_s) A (closed form), the gap reported is
 * still the geometric 0.7; g_s = 100 gives eps g A to O((g/g_s)^2); and the
 * tangent (dg scaled by 1 - tanh^2) against central differences on a warped
 * face and a tilted target where the saturation is well engaged (g ~ g_s). */
static void test_enforce_gap_saturation(void)
{
    plane_target t;
    TEST_OK(plane_target_create(&t, 0.7, 0.0, 0, 5.0));
    const double eps = 2.0, gs = 0.3;
    double area = flat_face_area();
    const double scales[2] = {gs, 100.0};
    for (int k = 0; k < 2; k++) {
        t.target.gap_saturation = scales[k];
        fin_enforce_point points[4] = {{0}};
        double f[12];
        TEST_CHECK(fin_enforce_face(&t.target, flat_face, eps, points, f, NULL) == 4, "4 hits");
        double fz = f[2] + f[5] + f[8] + f[11];
        TEST_CLOSE(points[0].gap, 0.7, 1e-14, 0, "the reported gap is the geometric one");
        TEST_CLOSE(fz, eps * scales[k] * tanh(0.7 / scales[k]) * area, 1e-12, 1e-12,
                   "saturated traction eps g_s tanh(g/g_s) A (closed form, round-off)");
        if (k == 1)
            TEST_CLOSE(fz, eps * 0.7 * area, 0, 2e-5, "g_s = 100: eps g A within (g/g_s)^2/3 = 1.6e-5");
        else
            TEST_CHECK(fz < 0.5 * eps * 0.7 * area, "g_s = 0.3: less than half the linear pull (%g)", fz);
    }
    fin_bvh_destroy(&t.bvh);
    TEST_OK(plane_target_create(&t, 0.8, 0.25, 0, 10.0));
    t.target.gap_saturation = 0.5;
    check_tangent_trials(&t, 11, 5, 0.0, "saturated gap");
    fin_bvh_destroy(&t.bvh);
}

/* Target ramp (start_share = 1 - r): on the parallel plane at 0.7 with every
 * point's starting gap 0.7, the force is eps (0.7 - share 0.7) A: zero at the
 * start (share 1), half at share 0.5, the full eps g A at share 0 (closed
 * form); the tangent, with starting gaps of 0.3 on a warped face and a tilted
 * target, against central differences (g_0 is a constant). */
static void test_enforce_target_ramp(void)
{
    plane_target t;
    TEST_OK(plane_target_create(&t, 0.7, 0.0, 0, 5.0));
    double area = flat_face_area();
    const double shares[3] = {1.0, 0.5, 0.0};
    for (int k = 0; k < 3; k++) {
        t.target.start_share = shares[k];
        fin_enforce_point points[4] = {{0}};
        for (int q = 0; q < 4; q++)
            points[q].gap_start = 0.7;
        double f[12];
        TEST_CHECK(fin_enforce_face(&t.target, flat_face, 2.0, points, f, NULL) == 4, "4 hits");
        double fz = f[2] + f[5] + f[8] + f[11];
        TEST_CLOSE(fz, 2.0 * 0.7 * (1.0 - shares[k]) * area, 1e-12, 1e-12,
                   "eps (g - share g_0) A (closed form, round-off)");
        TEST_CLOSE(points[0].gap, 0.7, 1e-14, 0, "the reported gap is the geometric one");
    }
    fin_bvh_destroy(&t.bvh);
    TEST_OK(plane_target_create(&t, 0.8, 0.25, 0, 10.0));
    t.target.start_share = 0.6;
    check_tangent_trials(&t, 5, 3, 0.3, "target ramp");
    fin_bvh_destroy(&t.bvh);
}

/*
 * Frozen hits (fin_enforce_target.frozen): a flat face between two target sheets,
 * z = +0.3 and z = -0.5.  Unfrozen the nearer sheet is hit (gap +0.3); the face
 * moved to z = -0.2 would hit the lower one (gap -0.3), frozen it keeps the upper
 * triangle's plane (gap +0.5, exact), and the frozen tangent agrees with central
 * differences there (nothing switches under the perturbations).  A Gauss point
 * without a previous hit gets none while frozen.
 */
static void test_enforce_frozen_hits(void)
{
    sheets_target t;
    TEST_OK(sheets_target_create(&t, 0.3, -0.5));
    fin_enforce_point points[4];
    for (int q = 0; q < 4; q++) {
        memset(&points[q], 0, sizeof points[q]);
        points[q].triangle = -1;
    }
    double f[12], K[144], x[12];
    TEST_CHECK(fin_enforce_face(&t.target, flat_face, 2.0, points, f, NULL) == 4, "4 hits");
    for (int q = 0; q < 4; q++)
        TEST_CLOSE(points[q].gap, 0.3, 1e-14, 0, "the nearer sheet (round-off)");
    int64_t upper = points[0].triangle;
    TEST_CHECK(upper == 0 || upper == 1, "a triangle of the upper sheet: %lld", (long long)upper);
    memcpy(x, flat_face, sizeof x);
    for (int a = 0; a < 4; a++)
        x[3 * a + 2] = -0.2;
    fin_enforce_point unfrozen[4];
    memcpy(unfrozen, points, sizeof unfrozen);
    fin_enforce_face(&t.target, x, 2.0, unfrozen, f, NULL);
    TEST_CLOSE(unfrozen[0].gap, -0.3, 1e-14, 0, "unfrozen: the lower sheet is nearer now");
    t.target.frozen = 1;
    TEST_CHECK(fin_enforce_face(&t.target, x, 2.0, points, f, K) == 4, "frozen: 4 hits");
    for (int q = 0; q < 4; q++) {
        TEST_CLOSE(points[q].gap, 0.5, 1e-14, 0, "frozen: the upper sheet's plane");
        TEST_CHECK(points[q].triangle >= 0 && points[q].triangle <= 1, "frozen: upper triangle kept");
    }
    double max_k, worst = tangent_fd_error(&t.target, x, 2.0, points, K, &max_k);
    /* as test_enforce_tangent_fd: 1e-6 of max |K| */
    TEST_CHECK(worst <= 1e-6 * max_k, "frozen tangent vs central differences: %.3g (max |K| %.3g)", worst, max_k);
    for (int q = 0; q < 4; q++)
        points[q].triangle = -1;
    TEST_CHECK(fin_enforce_face(&t.target, x, 2.0, points, f, NULL) == 0, "frozen without a previous hit: none");
    fin_bvh_destroy(&t.bvh);
}

TEST_MAIN(TEST(test_enforce_gap_saturation), TEST(test_enforce_target_ramp), TEST(test_enforce_frozen_hits), TEST(test_enforce_parallel_plane), TEST(test_enforce_flipped_target),
          TEST(test_enforce_tangent_fd))
