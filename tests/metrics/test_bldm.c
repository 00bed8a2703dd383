/* test_bldm.c: BLDM and surface distances against an independent brute force.
 *
 * The brute force below follows the paper's Appendix A text literally with
 * O(N M) loops and shares no code with metrics/bldm_core.c or core/bvh.c:
 * only the triangle closest-point kernel (fin_geom_closest_point_triangle,
 * verified on its own in tests/core/test_geom.c) is reused for the
 * point-to-surface distance.  Indices must agree exactly and distances to
 * 1e-12 mm (both compute the same formulas; the margin only covers a
 * different summation order in the normal).
 *
 * Analytic checks: concentric spheres (radii 10 and 10.5 mm) and a plane
 * against a noisy copy of itself.
 */
#include "bldm_core.h"
#include "geom.h"
#include "log.h"
#include "mesh.h"
#include "surface_io.h"
#include "test.h"

#include <math.h>
#include <omp.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

/* --- deterministic random numbers (splitmix64) ------------------------------ */
static uint64_t rng_state;
static double uniform(void) { return test_uniform(&rng_state); }
static double normal_deviate(void)
{
    double u = uniform(), v = uniform();
    return sqrt(-2 * log(u + 1e-300)) * cos(2 * M_PI * v);
}

/* Grid surface over [0, lx] x [0, ly]: z = amp sin(x) cos(0.7 y) + jitter; quads or triangles. */
static fin_mesh *grid_surface(int nx, int ny, double lx, double ly, double amp, double jitter,
                              int quads, double offset)
{
    fin_mesh *m = NULL;
    if (fin_mesh_create(&m) != FIN_OK)
        return NULL;
    double *xyz = malloc(3 * (size_t)nx * (size_t)ny * sizeof *xyz);
    for (int j = 0; j < ny; j++)
        for (int i = 0; i < nx; i++) {
            double *p = xyz + 3 * ((size_t)j * (size_t)nx + (size_t)i);
            p[0] = lx * i / (nx - 1) + jitter * (uniform() - 0.5) * lx / nx;
            p[1] = ly * j / (ny - 1) + jitter * (uniform() - 0.5) * ly / ny;
            p[2] = amp * sin(p[0]) * cos(0.7 * p[1]) + offset + jitter * 0.1 * (uniform() - 0.5);
        }
    fin_mesh_set_points(m, (size_t)nx * (size_t)ny, xyz);
    free(xyz);
    for (int j = 0; j + 1 < ny; j++)
        for (int i = 0; i + 1 < nx; i++) {
            int64_t a = (int64_t)j * nx + i, b = a + 1, c = a + nx + 1, d = a + nx;
            if (quads) {
                int64_t q[4] = {a, b, c, d};
                fin_mesh_add_cell(m, FIN_CELL_QUAD, 4, q);
            } else if (uniform() < 0.5) {
                int64_t t1[3] = {a, b, c}, t2[3] = {a, c, d};
                fin_mesh_add_cell(m, FIN_CELL_TRIANGLE, 3, t1);
                fin_mesh_add_cell(m, FIN_CELL_TRIANGLE, 3, t2);
            } else {
                int64_t t1[3] = {a, b, d}, t2[3] = {b, c, d};
                fin_mesh_add_cell(m, FIN_CELL_TRIANGLE, 3, t1);
                fin_mesh_add_cell(m, FIN_CELL_TRIANGLE, 3, t2);
            }
        }
    return m;
}

/* --- brute force -------------------------------------------------------------- */
static double bf_d2(const double *p, const double *q)
{
    double dx = p[0] - q[0], dy = p[1] - q[1], dz = p[2] - q[2];
    return dx * dx + dy * dy + dz * dz;
}

typedef struct brute {
    double *bldm, *fwd, *bwd, *dist_fe, *dist_target;
    int64_t *fwd_node, *fwd_cell;
} brute;

static void brute_free(brute *b)
{
    free(b->bldm), free(b->fwd), free(b->bwd), free(b->dist_fe), free(b->dist_target);
    free(b->fwd_node), free(b->fwd_cell);
}

/* Cell centroid and normal, written out again (vertex mean; quad normal from the diagonals). */
static int bf_cell(const fin_mesh *m, size_t c, double *centroid, double *normal)
{
    const int64_t *ids = fin_mesh_cell_points(m, c);
    size_t n = fin_mesh_cell_size(m, c);
    const double *v[4];
    for (size_t k = 0; k < n; k++)
        v[k] = m->points + 3 * ids[k];
    double e[3], f[3];
    for (int k = 0; k < 3; k++) {
        if (n == 3) {
            centroid[k] = (v[0][k] + v[1][k] + v[2][k]) / 3.0;
            e[k] = v[1][k] - v[0][k];
            f[k] = v[2][k] - v[0][k];
        } else {
            centroid[k] = 0.25 * (v[0][k] + v[1][k] + v[2][k] + v[3][k]);
            e[k] = v[2][k] - v[0][k];
            f[k] = v[3][k] - v[1][k];
        }
    }
    normal[0] = e[1] * f[2] - e[2] * f[1];
    normal[1] = e[2] * f[0] - e[0] * f[2];
    normal[2] = e[0] * f[1] - e[1] * f[0];
    double len = sqrt(normal[0] * normal[0] + normal[1] * normal[1] + normal[2] * normal[2]);
    if (len == 0)
        return 0;
    for (int k = 0; k < 3; k++)
        normal[k] /= len;
    return 1;
}

/* Distance from p to the triangles of m (quads split 0-2), all of them. */
static double bf_surface_distance(const fin_mesh *m, const double *p)
{
    double best = INFINITY;
    for (size_t c = 0; c < m->n_cells; c++) {
        const int64_t *ids = fin_mesh_cell_points(m, c);
        for (size_t k = 1; k + 1 < fin_mesh_cell_size(m, c); k++) {
            double d2 = fin_geom_closest_point_triangle(p, m->points + 3 * ids[0], m->points + 3 * ids[k],
                                                        m->points + 3 * ids[k + 1], NULL, NULL);
            best = d2 < best ? d2 : best;
        }
    }
    return sqrt(best);
}

/* distance_stride: check the surface distance on every stride-th node only (0: none). */
static void brute_bldm(const fin_mesh *fe, const fin_mesh *target, size_t stride, brute *b)
{
    size_t N = fe->n_points, M = target->n_points;
    b->bldm = calloc(N, sizeof(double));
    b->fwd = calloc(N, sizeof(double));
    b->bwd = calloc(N, sizeof(double));
    b->dist_target = calloc(N, sizeof(double));
    b->dist_fe = calloc(M, sizeof(double));
    b->fwd_node = calloc(N, sizeof(int64_t));
    b->fwd_cell = calloc(N, sizeof(int64_t));
    unsigned char *t_used = calloc(M, 1), *fe_used = calloc(N, 1);
    double *cent = calloc(3 * target->n_cells, sizeof(double));
    double *nrm = calloc(3 * target->n_cells, sizeof(double));
    unsigned char *ok = calloc(target->n_cells, 1);
    for (size_t c = 0; c < target->n_cells; c++) {
        ok[c] = (unsigned char)bf_cell(target, c, cent + 3 * c, nrm + 3 * c);
        for (size_t k = 0; ok[c] && k < fin_mesh_cell_size(target, c); k++)
            t_used[fin_mesh_cell_points(target, c)[k]] = 1;
    }
    for (size_t c = 0; c < fe->n_cells; c++)
        for (size_t k = 0; k < fin_mesh_cell_size(fe, c); k++)
            fe_used[fin_mesh_cell_points(fe, c)[k]] = 1;
    for (size_t i = 0; i < N; i++) {
        const double *p = fe->points + 3 * i;
        double best = INFINITY;
        size_t jbest = 0;
        for (size_t j = 0; j < M; j++) {
            if (!t_used[j])
                continue;
            double d2 = bf_d2(p, target->points + 3 * j);
            if (d2 < best) {
                best = d2;
                jbest = j;
            }
        }
        double cbest = INFINITY;
        size_t ebest = 0;
        for (size_t c = 0; c < target->n_cells; c++) {
            if (!ok[c])
                continue;
            int has = 0;
            for (size_t k = 0; k < fin_mesh_cell_size(target, c); k++)
                has |= (size_t)fin_mesh_cell_points(target, c)[k] == jbest;
            if (!has)
                continue;
            double d2 = bf_d2(p, cent + 3 * c);
            if (d2 < cbest) {
                cbest = d2;
                ebest = c;
            }
        }
        const double *cc = cent + 3 * ebest, *n = nrm + 3 * ebest;
        b->fwd[i] = fabs((p[0] - cc[0]) * n[0] + (p[1] - cc[1]) * n[1] + (p[2] - cc[2]) * n[2]);
        b->fwd_node[i] = (int64_t)jbest;
        b->fwd_cell[i] = (int64_t)ebest;
        if (stride && i % stride == 0)
            b->dist_target[i] = bf_surface_distance(target, p);
    }
    for (size_t j = 0; j < M; j++) {
        if (!t_used[j])
            continue;
        const double *q = target->points + 3 * j;
        double best = INFINITY;
        size_t ibest = 0;
        for (size_t i = 0; i < N; i++) {
            if (!fe_used[i])
                continue;
            double d2 = bf_d2(q, fe->points + 3 * i);
            if (d2 < best) {
                best = d2;
                ibest = i;
            }
        }
        double d = sqrt(best);
        if (d > b->bwd[ibest])
            b->bwd[ibest] = d;
        if (stride && j % stride == 0)
            b->dist_fe[j] = bf_surface_distance(fe, q);
    }
    for (size_t i = 0; i < N; i++)
        b->bldm[i] = fmax(b->fwd[i], b->bwd[i]);
    free(t_used), free(fe_used), free(cent), free(nrm), free(ok);
}

/* Compare; returns 0 on success (after reporting the first difference). */
static int compare(const fin_mesh *fe, const fin_mesh *target, size_t stride)
{
    fin_bldm_result r;
    if (fin_bldm_compute(fe, fe->points, NULL, target, target->points, NULL, &r) != FIN_OK) {
        test_fail_at(__FILE__, __LINE__, "fin_bldm_compute failed: %s", fin_last_error());
        return 1;
    }
    brute b;
    brute_bldm(fe, target, stride, &b);
    int bad = 0;
    for (size_t i = 0; i < fe->n_points && !bad; i++) {
        if (r.forward_node[i] != b.fwd_node[i] || r.forward_cell[i] != b.fwd_cell[i]) {
            test_fail_at(__FILE__, __LINE__, "node %zu: closest target node/cell %lld/%lld, brute %lld/%lld", i,
                         (long long)r.forward_node[i], (long long)r.forward_cell[i],
                         (long long)b.fwd_node[i], (long long)b.fwd_cell[i]);
            bad = 1;
        } else if (fabs(r.d_forward[i] - b.fwd[i]) > 1e-12 || r.d_backward[i] != b.bwd[i] ||
                   fabs(r.bldm[i] - b.bldm[i]) > 1e-12) {
            test_fail_at(__FILE__, __LINE__, "node %zu: forward %.17g/%.17g backward %.17g/%.17g", i,
                         r.d_forward[i], b.fwd[i], r.d_backward[i], b.bwd[i]);
            bad = 1;
        } else if (stride && i % stride == 0 && fabs(r.distance_to_target[i] - b.dist_target[i]) > 1e-12) {
            test_fail_at(__FILE__, __LINE__, "node %zu: distance to target %.17g, brute %.17g", i,
                         r.distance_to_target[i], b.dist_target[i]);
            bad = 1;
        }
    }
    for (size_t j = 0; j < target->n_points && !bad; j++)
        if (stride && j % stride == 0 && r.target_used[j] && fabs(r.distance_to_fe[j] - b.dist_fe[j]) > 1e-12) {
            test_fail_at(__FILE__, __LINE__, "target node %zu: distance to FE %.17g, brute %.17g", j,
                         r.distance_to_fe[j], b.dist_fe[j]);
            bad = 1;
        }
    brute_free(&b);
    fin_bldm_result_free(&r);
    return bad;
}

static void test_bldm_random_surfaces(void)
{
    rng_state = 12345;
    for (int trial = 0; trial < 3 && !test_failed(); trial++) {
        /* strongly jittered triangle target, coarser quad FE surface, shifted */
        fin_mesh *target = grid_surface(45, 40, 6, 5, 0.5 * trial, 1.5, 0, 0.0);
        fin_mesh *fe = grid_surface(25 + 5 * trial, 22, 6.2, 5.1, 0.4, 0.8, trial != 1, 0.05 * trial);
        TEST_CHECK(target && fe, "surfaces built");
        int bad = compare(fe, target, 7);
        bad |= compare(target, fe, 11); /* the other way round: triangles as FE, quads as target */
        fin_mesh_destroy(&target);
        fin_mesh_destroy(&fe);
        TEST_CHECK(!bad, "trial %d agrees with brute force", trial);
    }
}

/* Structured grids: many exact ties (equal distances), which the lowest-index rule must settle alike. */
static void test_bldm_wavy_ties(void)
{
    rng_state = 7;
    fin_mesh *target = grid_surface(41, 41, 8, 8, 1.0, 0.0, 1, 0.0);
    fin_mesh *fe = grid_surface(21, 21, 8, 8, 1.0, 0.0, 0, 0.1);
    fin_mesh *fe_same = grid_surface(41, 41, 8, 8, 1.0, 0.0, 1, 0.0);
    TEST_CHECK(target && fe && fe_same, "surfaces built");
    int bad = compare(fe, target, 5) || compare(target, fe, 5) || compare(fe_same, target, 0);
    fin_mesh_destroy(&target);
    fin_mesh_destroy(&fe);
    fin_mesh_destroy(&fe_same);
    TEST_CHECK(!bad, "structured grids agree with brute force");
}

static void test_bldm_real_valve(void)
{
    char ref[512], tgt[512];
    if (!test_shared_data_copy("texas-trivalve-1.1/healthy/reference.vtk", ref, sizeof ref) ||
        !test_shared_data_copy("texas-trivalve-1.1/healthy/target.vtk", tgt, sizeof tgt))
        return;
    fin_mesh *fe = NULL, *target = NULL;
    TEST_OK(fin_mesh_read(ref, &fe));
    TEST_OK(fin_mesh_read(tgt, &target));
    TEST_CHECK(fe->n_points != target->n_points, "two different surfaces");
    int bad = compare(fe, target, 97);
    fin_mesh_destroy(&fe);
    fin_mesh_destroy(&target);
    TEST_CHECK(!bad, "real valve surfaces agree with brute force");
}

/* UV sphere of radius r, nlat x nlon, as triangles. */
static fin_mesh *sphere(double r, int nlat, int nlon, double phase)
{
    return test_uv_sphere(r, nlat, nlon, phase, 0);
}

/*
 * Sphere r = 10 inside r2 = 10.5 (nodes of both on their spheres): the
 * node-to-surface distance is 0.5 mm up to the chordal error of the outer
 * triangulation, which lies inside its sphere by at most r2 (1 - cos(h/r2))
 * ~ h^2 / (2 r2) with h the longest edge: for 90 x 180 cells, h = 2 pi r2 /
 * 180 = 0.367 mm, so 0.0064 mm.  Inner nodes see the outer surface between
 * 0.5 - 0.0064 and 0.5; outer nodes see the inner surface between 0.5 and
 * 0.5 + the inner chordal error (0.0061 mm).  The BLDM forward part is the
 * projection on a chord's normal: the same bounds apply.
 */
static void test_bldm_concentric_spheres(void)
{
    fin_mesh *inner = sphere(10.0, 90, 180, 0.0), *outer = sphere(10.5, 90, 180, 0.37);
    fin_bldm_result r;
    TEST_OK(fin_bldm_compute(inner, inner->points, NULL, outer, outer->points, NULL, &r));
    double h_outer = 2 * M_PI * 10.5 / 180, h_inner = 2 * M_PI * 10.0 / 180;
    double chord_outer = h_outer * h_outer / (2 * 10.5), chord_inner = h_inner * h_inner / (2 * 10.0);
    int bad = 0;
    for (size_t i = 0; i < r.n_fe && !bad; i++) {
        if (!(r.distance_to_target[i] <= 0.5 + 1e-12 && r.distance_to_target[i] >= 0.5 - chord_outer))
            bad = 1, test_fail_at(__FILE__, __LINE__, "inner node %zu: distance %.9g outside [%.9g, 0.5]", i,
                                  r.distance_to_target[i], 0.5 - chord_outer);
        else if (!(fabs(r.d_forward[i] - 0.5) <= chord_outer + 1e-12))
            bad = 1, test_fail_at(__FILE__, __LINE__, "inner node %zu: d_forward %.9g", i, r.d_forward[i]);
    }
    for (size_t j = 0; j < r.n_target && !bad; j++)
        if (!(r.distance_to_fe[j] >= 0.5 - 1e-12 && r.distance_to_fe[j] <= 0.5 + chord_inner))
            bad = 1, test_fail_at(__FILE__, __LINE__, "outer node %zu: distance %.9g outside [0.5, %.9g]", j,
                                  r.distance_to_fe[j], 0.5 + chord_inner);
    double hausdorff = r.hausdorff;
    fin_bldm_result_free(&r);
    fin_mesh_destroy(&inner);
    fin_mesh_destroy(&outer);
    TEST_CHECK(!bad, "sphere distances within the chordal error");
    TEST_CLOSE(hausdorff, 0.5, chord_inner, 0, "vertex Hausdorff of concentric spheres: chordal error");
}

static int compare_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/*
 * Plane z = 0 (triangles, 1 mm spacing) against the same grid with Gaussian
 * noise sigma = 0.05 mm in z (seeded).  Over a flat target the distance of a
 * node is |z| (d_forward too: the target normal is z).  The sample median of
 * |z| estimates the half-normal median 0.674490 sigma with standard error
 * 1 / (2 f(m) sqrt(n)), f(m) = 2 phi(0.674490) / sigma = 0.6356 / sigma:
 * for n = 40401 that is 1.96e-4 mm; we allow 4 standard errors, 8e-4 mm.
 */
static void test_bldm_noisy_plane(void)
{
    rng_state = 99;
    fin_mesh *plane = grid_surface(201, 201, 200, 200, 0.0, 0.0, 0, 0.0);
    fin_mesh *noisy = NULL;
    TEST_OK(fin_mesh_copy(plane, &noisy));
    const double sigma = 0.05;
    for (size_t i = 0; i < noisy->n_points; i++)
        noisy->points[3 * i + 2] = sigma * normal_deviate();
    fin_bldm_result r;
    TEST_OK(fin_bldm_compute(noisy, noisy->points, NULL, plane, plane->points, NULL, &r));
    double *absz = malloc(r.n_fe * sizeof *absz);
    int bad = 0;
    for (size_t i = 0; i < r.n_fe; i++) {
        absz[i] = fabs(noisy->points[3 * i + 2]);
        /* 1e-12: the closest point's x, y come from barycentrics (rounding ~1e-14 mm) */
        if (fabs(r.d_forward[i] - absz[i]) > 1e-12 || fabs(r.distance_to_target[i] - absz[i]) > 1e-12)
            bad = 1;
    }
    qsort(absz, r.n_fe, sizeof *absz, compare_double);
    double median = absz[r.n_fe / 2]; /* n odd */
    free(absz);
    fin_bldm_result_free(&r);
    fin_mesh_destroy(&plane);
    fin_mesh_destroy(&noisy);
    TEST_CHECK(!bad, "distance to a flat target is |z|");
    TEST_CLOSE(median, 0.6744897501960817 * sigma, 8e-4, 0,
               "half-normal median: 4 standard errors of the sample median for n = 40401");
}

static void test_bldm_bad_inputs(void)
{
    fin_mesh *empty = NULL, *ok = grid_surface(5, 5, 1, 1, 0, 0, 1, 0);
    TEST_OK(fin_mesh_create(&empty));
    fin_bldm_result r;
    fin_log_capture(1);
    int s1 = fin_bldm_compute(empty, empty->points, NULL, ok, ok->points, NULL, &r);
    int s2 = fin_bldm_compute(ok, ok->points, NULL, empty, empty->points, NULL, &r);
    double *x = malloc(3 * ok->n_points * sizeof *x);
    memcpy(x, ok->points, 3 * ok->n_points * sizeof *x);
    x[3 * 7 + 1] = NAN;
    int s3 = fin_bldm_compute(ok, x, NULL, ok, ok->points, NULL, &r);
    fin_log_capture(0);
    free(x);
    fin_mesh_destroy(&empty);
    fin_mesh_destroy(&ok);
    TEST_CHECK(s1 == FIN_ERR_INPUT && s2 == FIN_ERR_INPUT, "empty surfaces rejected (%d, %d)", s1, s2);
    TEST_CHECK(s3 == FIN_ERR_INPUT && strstr(fin_last_error(), "node 7"), "NaN named: %s", fin_last_error());
}

/* Fail the n-th allocation for every n: each failure is reported and nothing leaks. */
/* One try of the torture: the BLDM of surfaces[0] to surfaces[1], then its result freed. */
static int compute_and_free(void *surfaces)
{
    const fin_mesh *const *s = surfaces;
    fin_bldm_result r;
    int status = fin_bldm_compute(s[0], s[0]->points, NULL, s[1], s[1]->points, NULL, &r);
    if (status == FIN_OK)
        fin_bldm_result_free(&r);
    return status;
}

static void test_bldm_allocation_torture(void)
{
    rng_state = 5;
    fin_mesh *fe = grid_surface(8, 7, 3, 3, 0.3, 0.5, 1, 0.1), *target = grid_surface(9, 9, 3, 3, 0.3, 0.5, 0, 0);
    omp_set_num_threads(1); /* the failure counter is not meant for threads */
    const fin_mesh *surfaces[2] = {fe, target};
    TEST_ALLOC_TORTURE("fin_bldm_compute", 400, compute_and_free, surfaces);
    omp_set_num_threads(omp_get_num_procs());
    fin_mesh_destroy(&fe);
    fin_mesh_destroy(&target);
}

TEST_MAIN(TEST(test_bldm_allocation_torture), TEST(test_bldm_random_surfaces), TEST(test_bldm_wavy_ties), TEST(test_bldm_real_valve),
          TEST(test_bldm_concentric_spheres), TEST(test_bldm_noisy_plane), TEST(test_bldm_bad_inputs))
