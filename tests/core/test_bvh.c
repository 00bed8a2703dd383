/* test_bvh.c: BVH and kd-tree queries against brute-force loops (exact).
 *
 * The trees promise the same answer as a loop over every triangle / point
 * with the same kernels and the lowest-index tie-break (bvh.h), so the
 * comparisons below demand equality of indices and of distances / ray
 * parameters, bit for bit.
 */
#include "bvh.h"
#include "geom.h"
#include "log.h"
#include "test.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

static uint64_t rng = 2024;
static double uniform(void) { return test_uniform(&rng); }

/* n random triangles of size ~ 0.1..1 in a 10 mm box, sharing some vertices. */
static void soup(size_t n, double **points, int64_t **tris)
{
    size_t np = 2 * n + 3;
    double *p = malloc(3 * np * sizeof *p);
    int64_t *t = malloc(3 * n * sizeof *t);
    for (size_t i = 0; i < np; i++) {
        size_t anchor = i / 3 * 3;
        for (int k = 0; k < 3; k++)
            p[3 * i + k] = i == anchor ? 10 * uniform() : p[3 * anchor + k] + (uniform() - 0.5);
    }
    for (size_t i = 0; i < n; i++) {
        size_t base = (i * 2) / 3 * 3;
        t[3 * i] = (int64_t)base;
        t[3 * i + 1] = (int64_t)(base + 1 + (i % 2));
        t[3 * i + 2] = (int64_t)(uniform() * (double)np);
    }
    *points = p;
    *tris = t;
}

static int check_nearest(const fin_bvh *bvh, const double *pts, const int64_t *tris, size_t n, const double *q,
                         double max_distance)
{
    fin_bvh_nearest got;
    int found = fin_bvh_nearest_point(bvh, q, max_distance, &got);
    double best = max_distance * max_distance;
    int64_t best_id = -1;
    for (size_t i = 0; i < n; i++) {
        double d2 = fin_geom_closest_point_triangle(q, pts + 3 * tris[3 * i], pts + 3 * tris[3 * i + 1],
                                                    pts + 3 * tris[3 * i + 2], NULL, NULL);
        if (d2 < best || (d2 == best && best_id < 0)) {
            best = d2;
            best_id = (int64_t)i;
        }
    }
    if (found != (best_id >= 0) || got.triangle != best_id || (found && got.distance2 != best)) {
        test_fail_at(__FILE__, __LINE__, "nearest: tree %lld (%.17g), brute %lld (%.17g)", (long long)got.triangle,
                     got.distance2, (long long)best_id, best);
        return 1;
    }
    return 0;
}

static int check_ray(const fin_bvh *bvh, const double *pts, const int64_t *tris, size_t n, const double *o,
                     const double *dir, double max_distance)
{
    fin_bvh_hit f, b;
    fin_bvh_ray(bvh, o, dir, max_distance, &f, &b);
    double len = fin_geom_norm(dir), tf = INFINITY, tb = -INFINITY;
    int64_t idf = -1, idb = -1;
    for (size_t i = 0; i < n; i++) {
        fin_geom_hit h;
        if (!fin_geom_ray_triangle(o, dir, pts + 3 * tris[3 * i], pts + 3 * tris[3 * i + 1],
                                   pts + 3 * tris[3 * i + 2], &h) ||
            !(fabs(h.t) * len <= max_distance))
            continue;
        if (h.t >= 0 && h.t < tf)
            tf = h.t, idf = (int64_t)i;
        else if (h.t < 0 && h.t > tb)
            tb = h.t, idb = (int64_t)i;
    }
    if (f.triangle != idf || b.triangle != idb || (idf >= 0 && f.t != tf) || (idb >= 0 && b.t != tb)) {
        test_fail_at(__FILE__, __LINE__, "ray: tree %lld/%lld (%.17g/%.17g), brute %lld/%lld (%.17g/%.17g)",
                     (long long)f.triangle, (long long)b.triangle, f.t, b.t, (long long)idf, (long long)idb, tf, tb);
        return 1;
    }
    return 0;
}

static void test_bvh_against_brute_force(void)
{
    double *pts;
    int64_t *tris;
    size_t n = 2000;
    soup(n, &pts, &tris);
    size_t np = 2 * n + 3;
    fin_bvh *bvh = NULL;
    TEST_OK(fin_bvh_create(np, pts, n, tris, &bvh));
    TEST_CHECK(fin_bvh_triangle_count(bvh) == n, "count");
    int bad = 0;
    for (int round = 0; round < 3 && !bad; round++) {
        for (int q = 0; q < 1000 && !bad; q++) {
            double p[3] = {12 * uniform() - 1, 12 * uniform() - 1, 12 * uniform() - 1};
            double limit = q % 3 == 0 ? (double)INFINITY : 0.3 * uniform();
            bad |= check_nearest(bvh, pts, tris, n, p, limit);
            /* a vertex and an edge midpoint: exact ties between triangles sharing them */
            size_t t = (size_t)q % n;
            bad |= check_nearest(bvh, pts, tris, n, pts + 3 * tris[3 * t], INFINITY);
            double dir[3] = {uniform() - 0.5, uniform() - 0.5, uniform() - 0.5};
            bad |= check_ray(bvh, pts, tris, n, p, dir, q % 2 ? (double)INFINITY : 3 * uniform());
            /* axis-aligned directions (zero components in the slab test) */
            double axis[3] = {0, 0, 0};
            axis[q % 3] = q % 2 ? 1 : -2;
            bad |= check_ray(bvh, pts, tris, n, p, axis, INFINITY);
        }
        /* move the points (a smooth warp plus noise) and refit */
        for (size_t i = 0; i < np; i++) {
            pts[3 * i] += 0.5 * sin(pts[3 * i + 1]) + 0.05 * (uniform() - 0.5);
            pts[3 * i + 2] += 0.3 * cos(pts[3 * i]);
        }
        TEST_OK(fin_bvh_refit(bvh, pts));
    }
    pts[5] = NAN;
    fin_log_capture(1);
    int s = fin_bvh_refit(bvh, pts);
    fin_log_capture(0);
    fin_bvh_destroy(&bvh);
    fin_bvh_destroy(&bvh);
    free(pts);
    free(tris);
    TEST_CHECK(!bad, "BVH queries equal brute force");
    TEST_CHECK(s == FIN_ERR_NUMERIC && strstr(fin_last_error(), "point 1"), "NaN refit named: %s",
               fin_last_error());
}

static void test_bvh_empty_and_bad(void)
{
    double p[3] = {0, 0, 0};
    fin_bvh *bvh = NULL;
    TEST_OK(fin_bvh_create(1, p, 0, NULL, &bvh));
    fin_bvh_nearest near;
    fin_bvh_hit hit;
    TEST_CHECK(fin_bvh_nearest_point(bvh, p, INFINITY, &near) == 0 && near.triangle == -1, "empty: none");
    TEST_CHECK(fin_bvh_ray(bvh, p, p, 1, &hit, NULL) == 0 && hit.triangle == -1, "empty ray: none");
    fin_bvh_destroy(&bvh);
    int64_t bad_tri[3] = {0, 1, 5};
    double pts[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    fin_log_capture(1);
    TEST_CHECK(fin_bvh_create(3, pts, 1, bad_tri, &bvh) == FIN_ERR_INPUT, "id out of range rejected");
    fin_log_capture(0);
    TEST_CHECK(strstr(fin_last_error(), "triangle 0"), "message names the triangle: %s", fin_last_error());
}

static void test_point_tree_against_brute_force(void)
{
    size_t n = 5000;
    double *pts = malloc(3 * n * sizeof *pts);
    unsigned char *use = malloc(n);
    for (size_t i = 0; i < n; i++) {
        /* a coarse lattice: many exact ties; some duplicates */
        for (int k = 0; k < 3; k++)
            pts[3 * i + k] = floor(8 * uniform()) * 0.5;
        use[i] = (unsigned char)(uniform() < 0.8);
    }
    fin_point_tree *tree = NULL, *all = NULL;
    TEST_OK(fin_point_tree_create(n, pts, use, &tree));
    TEST_OK(fin_point_tree_create(n, pts, NULL, &all));
    int bad = 0;
    for (int q = 0; q < 3000 && !bad; q++) {
        double p[3];
        for (int k = 0; k < 3; k++)
            p[k] = q % 2 ? floor(10 * uniform()) * 0.25 - 0.5 : 5 * uniform() - 0.5;
        for (int which = 0; which < 2; which++) {
            double d2;
            int64_t got = fin_point_tree_nearest(which ? all : tree, p, &d2);
            double best = INFINITY;
            int64_t id = -1;
            for (size_t i = 0; i < n; i++) {
                if (!which && !use[i])
                    continue;
                double e = fin_geom_distance2(p, pts + 3 * i);
                if (e < best)
                    best = e, id = (int64_t)i;
            }
            if (got != id || d2 != best) {
                test_fail_at(__FILE__, __LINE__, "query %d: tree %lld (%g), brute %lld (%g)", q, (long long)got, d2,
                             (long long)id, best);
                bad = 1;
            }
        }
    }
    fin_point_tree_destroy(&tree);
    fin_point_tree_destroy(&all);
    memset(use, 0, n);
    TEST_OK(fin_point_tree_create(n, pts, use, &tree));
    double z[3] = {0, 0, 0};
    TEST_CHECK(fin_point_tree_nearest(tree, z, NULL) == -1, "empty tree: -1");
    fin_point_tree_destroy(&tree);
    free(pts);
    free(use);
    TEST_CHECK(!bad, "kd-tree equals brute force");
}

static void test_bvh_within(void)
{
    double *pts;
    int64_t *tris;
    size_t n = 1500;
    soup(n, &pts, &tris);
    fin_bvh *bvh = NULL;
    TEST_OK(fin_bvh_create(2 * n + 3, pts, n, tris, &bvh));
    int64_t got[1500], want[1500];
    int bad = 0;
    for (int q = 0; q < 300 && !bad; q++) {
        double p[3] = {10 * uniform(), 10 * uniform(), 10 * uniform()}, radius = 1.5 * uniform();
        size_t count = fin_bvh_within(bvh, p, radius, got, n), expect = 0;
        for (size_t i = 0; i < n; i++)
            if (fin_geom_closest_point_triangle(p, pts + 3 * tris[3 * i], pts + 3 * tris[3 * i + 1],
                                                pts + 3 * tris[3 * i + 2], NULL, NULL) <= radius * radius)
                want[expect++] = (int64_t)i;
        if (count != expect || memcmp(got, want, count * sizeof *got) != 0) {
            test_fail_at(__FILE__, __LINE__, "query %d: %zu triangles, brute force %zu", q, count, expect);
            bad = 1;
        }
        if (expect > 2 && fin_bvh_within(bvh, p, radius, got, 2) != expect)
            bad = 1, test_fail_at(__FILE__, __LINE__, "small buffer: count still returned");
    }
    fin_bvh_destroy(&bvh);
    free(pts);
    free(tris);
    TEST_CHECK(!bad, "range queries equal brute force");
}

TEST_MAIN(TEST(test_bvh_within), TEST(test_bvh_against_brute_force), TEST(test_bvh_empty_and_bad), TEST(test_point_tree_against_brute_force))
