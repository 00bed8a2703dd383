/* test_geom.c: geometry kernels against their defining properties.
 *
 * Closest point: the projection q of p onto a convex set (the triangle) is
 * characterized by (p - q) . (v - q) <= 0 for every v in the set, which for
 * a triangle it suffices to check at the three vertices; we check that with
 * a tolerance of 1e-12 times the squared size (rounding of the products),
 * plus barycentrics in [0, 1] summing to 1 and q = sum w_k v_k.
 * Rays: a line through a known point of the triangle must hit it there.
 */
#include "geom.h"
#include "log.h"
#include "test.h"

#include <math.h>
#include <stdint.h>
#include <string.h>

static uint64_t rng = 42;
static double uniform(void) { return test_uniform(&rng); }
static void random_point(double *p, double scale)
{
    for (int k = 0; k < 3; k++)
        p[k] = scale * (2 * uniform() - 1);
}

static void test_geom_closest_point_optimality(void)
{
    for (int trial = 0; trial < 20000; trial++) {
        double a[3], b[3], c[3], p[3], q[3], w[3];
        random_point(a, 1), random_point(b, 1), random_point(c, 1), random_point(p, 2);
        int kind = trial % 10;
        if (kind == 7) /* collinear */
            for (int k = 0; k < 3; k++)
                c[k] = a[k] + 0.3 * (b[k] - a[k]);
        else if (kind == 8) /* two coincident vertices */
            memcpy(c, b, sizeof b);
        else if (kind == 9) /* all coincident */
            memcpy(b, a, sizeof a), memcpy(c, a, sizeof a);
        double d2 = fin_geom_closest_point_triangle(p, a, b, c, q, w);
        TEST_CHECK(w[0] >= 0 && w[1] >= 0 && w[2] >= 0 && fabs(w[0] + w[1] + w[2] - 1) < 1e-14,
                   "trial %d: barycentrics %g %g %g", trial, w[0], w[1], w[2]);
        for (int k = 0; k < 3; k++)
            TEST_CLOSE(q[k], w[0] * a[k] + w[1] * b[k] + w[2] * c[k], 1e-15, 0, "q = sum w v");
        TEST_CLOSE(d2, fin_geom_distance2(p, q), 0, 0, "returned d2 is |p - q|^2 exactly");
        const double *v[3] = {a, b, c};
        for (int k = 0; k < 3; k++) {
            double pq[3] = {p[0] - q[0], p[1] - q[1], p[2] - q[2]};
            double vq[3] = {v[k][0] - q[0], v[k][1] - q[1], v[k][2] - q[2]};
            TEST_CHECK(fin_geom_dot(pq, vq) <= 1e-12, "trial %d: not the projection (vertex %d: %g)", trial,
                       k, fin_geom_dot(pq, vq));
        }
    }
}

static void test_geom_ray_hits(void)
{
    for (int trial = 0; trial < 20000; trial++) {
        double a[3], b[3], c[3], dir[3], o[3];
        random_point(a, 1), random_point(b, 1), random_point(c, 1), random_point(dir, 1);
        double u = uniform(), v = uniform() * (1 - u), w = 1 - u - v, t = 4 * uniform() - 2;
        double x[3];
        for (int k = 0; k < 3; k++) {
            x[k] = u * a[k] + v * b[k] + w * c[k];
            o[k] = x[k] - t * dir[k];
        }
        double n[3];
        fin_geom_triangle_normal(a, b, c, n);
        double ndir = fabs(fin_geom_dot(n, dir)) / fin_geom_norm(dir);
        if (ndir < 1e-3 || fin_geom_triangle_area(a, b, c) < 1e-3)
            continue; /* near-grazing rays or slivers: conditioning too poor for a 1e-9 check */
        fin_geom_hit hit;
        TEST_CHECK(fin_geom_ray_triangle(o, dir, a, b, c, &hit), "trial %d: ray through an interior point missed",
                   trial);
        TEST_CLOSE(hit.t, t, 1e-9, 0, "ray parameter (conditioning 1/(area * cos) < 1e6)");
        TEST_CLOSE(hit.u, u, 1e-9, 0, "barycentric u");
        TEST_CLOSE(hit.w, w, 1e-9, 0, "barycentric w");
        /* the same line through a point outside (u = -0.1) misses */
        for (int k = 0; k < 3; k++)
            o[k] = (-0.1 * a[k] + 0.55 * b[k] + 0.55 * c[k]) - t * dir[k];
        TEST_CHECK(!fin_geom_ray_triangle(o, dir, a, b, c, &hit), "trial %d: outside point hit", trial);
    }
}

/* Rays through a shared edge and a shared vertex of a fan never fall through. */
static void test_geom_ray_edges_watertight(void)
{
    const double center[3] = {0.1, -0.2, 0.3};
    double ring[8][3];
    for (int k = 0; k < 8; k++) {
        double ang = 2 * M_PI * k / 8 + 0.1;
        ring[k][0] = center[0] + cos(ang), ring[k][1] = center[1] + sin(ang), ring[k][2] = center[2] + 0.1 * k;
    }
    for (int trial = 0; trial < 5000; trial++) {
        int e = trial % 8;
        double s = uniform();
        double x[3], dir[3], o[3];
        for (int k = 0; k < 3; k++)
            x[k] = trial % 3 == 0 ? center[k] : center[k] + s * (ring[e][k] - center[k]);
        random_point(dir, 1);
        dir[2] += 2; /* roughly across the fan */
        for (int k = 0; k < 3; k++)
            o[k] = x[k] - 3 * dir[k];
        int hits = 0;
        for (int f = 0; f < 8; f++) {
            fin_geom_hit hit;
            hits += fin_geom_ray_triangle(o, dir, center, ring[f], ring[(f + 1) % 8], &hit);
        }
        TEST_CHECK(hits >= 1, "trial %d: a ray through a shared edge/vertex hit no triangle", trial);
    }
}

static void test_geom_areas_normals(void)
{
    const double a[3] = {0, 0, 0}, b[3] = {3, 0, 0}, c[3] = {3, 4, 0}, d[3] = {0, 4, 0};
    double n[3], cen[3];
    TEST_CLOSE(fin_geom_triangle_normal(a, b, c, n), 6.0, 1e-15, 0, "right triangle 3-4: area 6");
    TEST_CHECK(n[0] == 0 && n[1] == 0 && n[2] == 1, "normal +z");
    TEST_CLOSE(fin_geom_quad_normal(a, b, c, d, n), 12.0, 1e-15, 0, "3 x 4 rectangle");
    TEST_CHECK(n[2] == 1, "quad normal +z");
    fin_geom_quad_centroid(a, b, c, d, cen);
    TEST_CHECK(cen[0] == 1.5 && cen[1] == 2 && cen[2] == 0, "quad centroid");
    fin_geom_triangle_centroid(a, b, c, cen);
    TEST_CLOSE(cen[0], 2.0, 1e-15, 0, "triangle centroid x");
    /* planar random quad: vector area = sum of its two triangles */
    for (int trial = 0; trial < 1000; trial++) {
        double p[4][3], v1[3], v2[3], vq[3];
        for (int k = 0; k < 4; k++) {
            double ang = 2 * M_PI * (k + 0.4 * uniform()) / 4, r = 0.5 + uniform();
            p[k][0] = r * cos(ang), p[k][1] = r * sin(ang), p[k][2] = 0.3 * p[k][0] - 0.2 * p[k][1];
        }
        fin_geom_triangle_area_vector(p[0], p[1], p[2], v1);
        fin_geom_triangle_area_vector(p[0], p[2], p[3], v2);
        fin_geom_quad_area_vector(p[0], p[1], p[2], p[3], vq);
        for (int k = 0; k < 3; k++)
            TEST_CLOSE(vq[k], v1[k] + v2[k], 1e-14, 0, "quad vector area = two triangles (rounding)");
    }
    double z[3] = {0, 0, 0};
    TEST_CHECK(fin_geom_triangle_normal(a, a, b, n) == 0 && n[0] == 0 && n[1] == 0 && n[2] == 0,
               "degenerate triangle: zero normal");
    TEST_CHECK(fin_geom_normalize(z) == 0, "normalize zero vector");
}

static void test_geom_plane_and_eigen(void)
{
    double pts[3 * 200], normal_true[3] = {0.3, -0.5, 0.8};
    fin_geom_normalize(normal_true);
    double t1[3] = {1, 0, 0}, t2[3];
    double s = fin_geom_dot(t1, normal_true);
    for (int k = 0; k < 3; k++)
        t1[k] -= s * normal_true[k];
    fin_geom_normalize(t1);
    fin_geom_cross(normal_true, t1, t2);
    for (int i = 0; i < 200; i++) {
        double x = 10 * uniform() - 5, y = 3 * uniform();
        for (int k = 0; k < 3; k++)
            pts[3 * i + k] = 1.0 + x * t1[k] + y * t2[k] + 2.0 * normal_true[k];
    }
    double c[3], n[3];
    TEST_OK(fin_geom_best_fit_plane(200, pts, c, n));
    for (int k = 0; k < 3; k++)
        TEST_CLOSE(fabs(n[k]), fabs(normal_true[k]), 1e-12, 0, "exactly planar points: normal to rounding");
    for (int i = 0; i < 200; i++) {
        double v[3] = {pts[3 * i] - c[0], pts[3 * i + 1] - c[1], pts[3 * i + 2] - c[2]};
        TEST_CLOSE(fin_geom_dot(v, n), 0, 1e-12, 0, "points on the fitted plane");
    }
    fin_log_capture(1);
    TEST_CHECK(fin_geom_best_fit_plane(2, pts, c, n) == FIN_ERR_INPUT, "2 points: no plane");
    double same[9] = {1, 1, 1, 1, 1, 1, 1, 1, 1};
    TEST_CHECK(fin_geom_best_fit_plane(3, same, c, n) == FIN_ERR_INPUT, "coincident points: no plane");
    fin_log_capture(0);
    for (int trial = 0; trial < 1000; trial++) {
        double m[9], values[3], vectors[9];
        for (int i = 0; i < 3; i++)
            for (int j = i; j < 3; j++)
                m[3 * i + j] = m[3 * j + i] = 2 * uniform() - 1;
        fin_geom_symmetric_eigen3(m, values, vectors);
        TEST_CHECK(values[0] <= values[1] && values[1] <= values[2], "ascending eigenvalues");
        for (int k = 0; k < 3; k++)
            for (int i = 0; i < 3; i++) {
                double mv = m[3 * i] * vectors[3 * k] + m[3 * i + 1] * vectors[3 * k + 1] +
                            m[3 * i + 2] * vectors[3 * k + 2];
                TEST_CLOSE(mv, values[k] * vectors[3 * k + i], 1e-12, 0, "A v = lambda v (Jacobi to rounding)");
            }
    }
}

/* Jacobian of the bilinear map of a planar quad (points in the x-y plane) at (xi, eta). */
static double planar_quad_jacobian(const double x[4][3], double xi, double eta)
{
    double dxi[4] = {-(1 - eta), (1 - eta), (1 + eta), -(1 + eta)};
    double deta[4] = {-(1 - xi), -(1 + xi), (1 + xi), (1 - xi)};
    double g1[2] = {0, 0}, g2[2] = {0, 0};
    for (int k = 0; k < 4; k++)
        for (int d = 0; d < 2; d++) {
            g1[d] += 0.25 * dxi[k] * x[k][d];
            g2[d] += 0.25 * deta[k] * x[k][d];
        }
    return g1[0] * g2[1] - g1[1] * g2[0];
}

static void test_geom_quad_folded(void)
{
    /* named cases: square, bow-tie (two nodes swapped), dart (one node pushed past the diagonal) */
    double square[4][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
    double bowtie[4][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}};
    double dart[4][3] = {{0, 0, 0}, {1, 0, 0}, {0.3, 0.3, 0}, {0, 1, 0}};
    double warped[4][3] = {{0, 0, 0.4}, {1, 0, -0.4}, {1, 1, 0.4}, {0, 1, -0.4}};
    TEST_CHECK(!fin_geom_quad_folded(square[0], square[1], square[2], square[3]), "square is not folded");
    TEST_CHECK(fin_geom_quad_folded(bowtie[0], bowtie[1], bowtie[2], bowtie[3]), "bow-tie is folded");
    TEST_CHECK(fin_geom_quad_folded(dart[0], dart[1], dart[2], dart[3]), "dart is folded");
    TEST_CHECK(!fin_geom_quad_folded(warped[0], warped[1], warped[2], warped[3]),
               "a warped quad whose projection is convex is not folded");
    /* Random planar quads against the Jacobian sampled on a 21 x 21 grid of the parent
     * square: for a planar bilinear quad det J is linear in xi and in eta, so its
     * smallest value is at a corner and the corner test is exact; a quad whose sampled
     * det J has both signs must be called folded and one with one sign not.  Quads with
     * |det J| < 1e-9 somewhere on the grid are skipped (the sign there is rounding). */
    int folded_seen = 0, fine_seen = 0;
    for (int trial = 0; trial < 2000; trial++) {
        double x[4][3];
        for (int k = 0; k < 4; k++) {
            x[k][0] = 2 * uniform() - 1;
            x[k][1] = 2 * uniform() - 1;
            x[k][2] = 0;
        }
        double lo = INFINITY, hi = -INFINITY, smallest = INFINITY;
        for (int i = 0; i <= 20; i++)
            for (int j = 0; j <= 20; j++) {
                double det = planar_quad_jacobian(x, -1 + 0.1 * i, -1 + 0.1 * j);
                lo = fmin(lo, det);
                hi = fmax(hi, det);
                smallest = fmin(smallest, fabs(det));
            }
        if (smallest < 1e-9)
            continue;
        int expected = lo < 0 && hi > 0;
        /* the same quad turned out of the x-y plane: the test must not depend on the frame */
        double r[4][3];
        for (int k = 0; k < 4; k++) {
            r[k][0] = 0.6 * x[k][0] + 0.8 * x[k][2] + 3.0;
            r[k][1] = x[k][1] - 2.0;
            r[k][2] = -0.8 * x[k][0] + 0.6 * x[k][2] + 1.0;
        }
        TEST_CHECK(fin_geom_quad_folded(x[0], x[1], x[2], x[3]) == expected,
                   "trial %d: corner test %d, sampled Jacobian says %d", trial,
                   fin_geom_quad_folded(x[0], x[1], x[2], x[3]), expected);
        TEST_CHECK(fin_geom_quad_folded(r[0], r[1], r[2], r[3]) == expected, "trial %d: rotated", trial);
        folded_seen += expected;
        fine_seen += !expected;
    }
    TEST_CHECK(folded_seen > 100 && fine_seen > 100, "both kinds sampled (%d folded, %d not)", folded_seen,
               fine_seen);
}

TEST_MAIN(TEST(test_geom_closest_point_optimality), TEST(test_geom_ray_hits),
          TEST(test_geom_ray_edges_watertight), TEST(test_geom_areas_normals), TEST(test_geom_plane_and_eigen),
          TEST(test_geom_quad_folded))
