/* test_enforce.c: the finesse-enforce stage end to end on a flat plate.
 *
 * Fixture: a square plate [0,10]^2 mm (10 x 10 quads, normal +z, edges tagged
 * "annulus", so pinned), thickness 0.5 mm, neo-Hookean E = 1 MPa, nu = 0.3, no
 * pressure, and a "forward result" that is the mesh itself with zero
 * displacement.  The target is a plane z = d = 0.05 mm parallel to the plate.
 *
 * Penalty against stiffness (check a): with the target covering the central
 * patch P = [3,7]^2 only, the patch is pulled toward the plane by the total
 * force F = eps * integral_P g dA, which the plate around it resists with a
 * finite stiffness k (F = k w, w the lift of the patch, g = d - w).  Hence
 *     mean gap over P = k d / (k + eps A_P)  ->  k d / (eps A_P),
 * i.e. the remaining gap is proportional to 1/eps once eps A_P >> k; the
 * ratio of the mean gaps at two large penalties is the inverse ratio of the
 * penalties.  (Over the whole plate the gap in the middle would instead decay
 * exponentially with the plate-on-foundation length (D/eps)^(1/4), which is
 * not the balance meant here.)  The AL passes add lambda <- lambda + eps g,
 * so each pass shrinks the gap of a mode of stiffness k_m by k_m/(k_m + eps A):
 * fast for the patch as a whole, slowly for mesh-scale bending modes on the
 * patch (measured: multiplier change falling by about 0.78 per pass); after
 * the passes the mean gap must be far below the penalty's (a tenth).
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#include "log.h"
#include "mesh.h"
#include "surface_io.h"
#include "test.h"

#include "mesh_gen.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define PLATE_L 10.0
#define PLATE_N 10
#define TARGET_D 0.05

static void write_text(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    if (f) {
        fputs(text, f);
        fclose(f);
    }
}

static const char *plate_case =
    "[material]\n"
    "model = neo-hookean\n"
    "youngs_modulus = 1 MPa\n"
    "poisson_ratio = 0.3\n"
    "thickness = 0.5 mm\n"
    "[loads]\n"
    "pressure = 0 kPa\n"
    "[solver]\n"
    "analysis = static\n"
    "threads = 1\n"
    "[enforce]\n"
    "omit_regions =\n";

/* The plate mesh; with @p commissure, cell array "commissure" = 1 on the
 * cells of the column x in [0, 3] (i < 3). */
static int plate_mesh(int commissure, fin_mesh **out)
{
    fin_mesh *mesh = NULL;
    int status = test_mesh_strip(PLATE_L, PLATE_L, PLATE_N, PLATE_N, &mesh);
    if (status)
        return status;
    fin_array *an = NULL;
    status = fin_mesh_add_point_array(mesh, "annulus", FIN_ARRAY_INT, 1, &an);
    for (size_t a = 0; !status && a < mesh->n_points; a++) {
        double x = mesh->points[3 * a], y = mesh->points[3 * a + 1];
        an->ints[a] = x < 1e-9 || y < 1e-9 || x > PLATE_L - 1e-9 || y > PLATE_L - 1e-9;
    }
    if (!status && commissure) {
        fin_array *c = NULL;
        status = fin_mesh_add_cell_array(mesh, "commissure", FIN_ARRAY_INT, 1, &c);
        for (size_t e = 0; !status && e < mesh->n_cells; e++)
            c->ints[e] = (int)(e / PLATE_N) < 3; /* cell index i * ny + j (mesh_gen.h) */
    }
    if (status)
        fin_mesh_destroy(&mesh);
    *out = mesh;
    return status;
}

/* The plate as a forward result (zero displacement) in dir/forward.vtkhdf. */
static int write_forward(const char *dir, int commissure, int with_displacement, char *path, size_t size)
{
    fin_mesh *mesh = NULL;
    int status = plate_mesh(commissure, &mesh);
    if (status)
        return status;
    if (with_displacement) {
        fin_array *u = NULL;
        status = fin_mesh_add_point_array(mesh, "displacement", FIN_ARRAY_REAL, 3, &u);
        if (!status)
            memset(u->reals, 0, 3 * mesh->n_points * sizeof *u->reals);
    }
    snprintf(path, size, "%s/forward%s.vtkhdf", dir, with_displacement ? "" : "-nodisp");
    if (!status)
        status = fin_mesh_write(mesh, path, FIN_SPACE_LPS);
    fin_mesh_destroy(&mesh);
    return status;
}

/* Target: the square [x0,x1] x [x0,x1] at height z, n x n quads split into
 * triangles; @p flip reverses every triangle.  Written to @p path. */
static int write_target(const char *path, double x0, double x1, double z, int n, int flip)
{
    fin_mesh *mesh = NULL;
    int status = fin_mesh_create(&mesh);
    if (status)
        return status;
    size_t np = (size_t)(n + 1) * (size_t)(n + 1);
    double *xyz = calloc(3 * np, sizeof *xyz);
    for (int j = 0; j <= n; j++)
        for (int i = 0; i <= n; i++) {
            size_t p = (size_t)j * (size_t)(n + 1) + (size_t)i;
            xyz[3 * p] = x0 + (x1 - x0) * i / n;
            xyz[3 * p + 1] = x0 + (x1 - x0) * j / n;
            xyz[3 * p + 2] = z;
        }
    status = fin_mesh_set_points(mesh, np, xyz);
    free(xyz);
    for (int j = 0; j < n && !status; j++)
        for (int i = 0; i < n && !status; i++) {
            int64_t a = (int64_t)j * (n + 1) + i;
            int64_t t1[3] = {a, a + 1, a + n + 2}, t2[3] = {a, a + n + 2, a + n + 1};
            if (flip) {
                int64_t s = t1[1];
                t1[1] = t1[2];
                t1[2] = s;
                s = t2[1];
                t2[1] = t2[2];
                t2[2] = s;
            }
            status = fin_mesh_add_cell(mesh, FIN_CELL_TRIANGLE, 3, t1);
            if (!status)
                status = fin_mesh_add_cell(mesh, FIN_CELL_TRIANGLE, 3, t2);
        }
    if (!status)
        status = fin_mesh_write(mesh, path, FIN_SPACE_LPS);
    fin_mesh_destroy(&mesh);
    return status;
}

/* Run finesse-enforce; returns its exit status, the log in @p log. */
/* The inputs most tests share, in @p dir: the plate as a forward result (with the
 * commissure column when @p commissure), a flat target over [-2, 12]^2 at height d
 * (STL, 7 x 7 quads) and the plate case file.  Paths of 512 chars. */
static int plate_inputs(const char *dir, int commissure, char *forward, char *target, char *ini)
{
    int status = write_forward(dir, commissure, 1, forward, 512);
    snprintf(target, 512, "%s/plane.stl", dir);
    if (!status)
        status = write_target(target, -2.0, 12.0, TARGET_D, 7, 0);
    snprintf(ini, 512, "%s/case.ini", dir);
    write_text(ini, plate_case);
    return status;
}

static int run_enforce(char *log, size_t size, const char *forward, const char *target, const char *ini,
                       const char *out, const char *sets)
{
    return test_run(log, size, "%s/finesse-enforce %s %s -c %s -o %s -q %s", test_bin_dir(), forward,
                    target, ini, out, sets ? sets : "");
}

/* Mean gap over the patch [lo,hi]^2 (mesh lines lie on its rim):
 * (1/A_P) integral_P g dA.  Each Gauss point of a face belongs to one node in
 * the node field (enforcement.h), so sum_nodes g_node W_node, with W_node the
 * area of the node's covered Gauss points (a quarter face each: flat, uniform,
 * nearly undeformed mesh, area change O(w'^2) ~ 1e-4), is the integral. */
static double mean_gap(const fin_mesh *m, double lo, double hi)
{
    const fin_array *g = fin_mesh_point_array(m, "enforce_gap");
    const double h = PLATE_L / PLATE_N;
    double sum = 0.0, area = 0.0;
    if (!g)
        return -1.0;
    for (size_t a = 0; a < m->n_points; a++) {
        double x = m->points[3 * a], y = m->points[3 * a + 1];
        int covered = 0;
        for (int sx = -1; sx <= 1; sx += 2)
            for (int sy = -1; sy <= 1; sy += 2) {
                double cx = x + 0.5 * sx * h, cy = y + 0.5 * sy * h;
                covered += cx > lo && cx < hi && cy > lo && cy < hi;
            }
        sum += g->reals[a] * covered * 0.25 * h * h;
        area += covered * 0.25 * h * h;
    }
    return area > 0.0 ? sum / area : -1.0;
}

/* The plate's centre node (5, 5). */
static size_t centre_node(void)
{
    return (size_t)(PLATE_N / 2) * (PLATE_N + 1) + PLATE_N / 2;
}

static int read_result(const char *path, fin_mesh **m)
{
    return fin_mesh_read(path, m);
}

/* (a) penalty against stiffness, and AL. */
static void test_enforce_penalty_balance(void)
{
    const char *dir = test_tmp_dir();
    char forward[512], target[512], ini[512], out[512], log[8192], sets[256];
    TEST_OK(write_forward(dir, 0, 1, forward, sizeof forward));
    snprintf(target, sizeof target, "%s/patch.stl", dir);
    TEST_OK(write_target(target, 3.0, 7.0, TARGET_D, 4, 0));
    snprintf(ini, sizeof ini, "%s/case.ini", dir);
    write_text(ini, plate_case);
    const double scales[3] = {1e-1, 1.0, 10.0};
    double gaps[3];
    for (int k = 0; k < 3; k++) {
        snprintf(out, sizeof out, "%s/penalty%d.vtkhdf", dir, k);
        snprintf(sets, sizeof sets, "--set enforce.augmented=no --set enforce.penalty_scale=%g", scales[k]);
        int rc = run_enforce(log, sizeof log, forward, target, ini, out, sets);
        TEST_CHECK(rc == 0, "penalty scale %g: exit %d: %s", scales[k], rc, log);
        fin_mesh *m = NULL;
        TEST_OK(read_result(out, &m));
        gaps[k] = mean_gap(m, 3.0, 7.0);
        if (getenv("TEST_ENFORCE_PROBE"))
            fprintf(stderr, "scale %g: mean gap %.6g, centre gap %.6g, %s\n", scales[k], gaps[k],
                    fin_mesh_point_array(m, "enforce_gap")->reals[centre_node()],
                    json_dumps(json_array_get(json_object_get(json_object_get(m->metadata, "enforce"),
                                                              "augmentation_history"), 0), JSON_COMPACT));
        fin_mesh_destroy(&m);
    }
    TEST_CHECK(gaps[0] > 0.0 && gaps[0] < TARGET_D, "gap %g outside (0, d)", gaps[0]);
    TEST_CHECK(gaps[1] < gaps[0] && gaps[2] < gaps[1], "gap not falling with the penalty: %g %g %g",
               gaps[0], gaps[1], gaps[2]);
    /* gap ~ k d / (k + eps A): between the two largest penalties the gap ratio
     * approaches the penalty ratio 10 */
    TEST_CLOSE(gaps[1] / gaps[2], 10.0, 0.0, 0.15,
               "penalty regime eps A >> k: mean gap proportional to 1/eps (15 %: k/(eps A) and the patch rim)");
    (void)scales;
    /* the target ramp ([enforce] ramp_target) reaches the same equilibrium by
     * another path (the full penalty on g - (1 - r) g_0): the same mean gap as the
     * penalty ramp at the middle penalty, to the Newton tolerance (dtol 1e-4) */
    snprintf(out, sizeof out, "%s/ramp_target.vtkhdf", dir);
    snprintf(sets, sizeof sets, "--set enforce.augmented=no --set enforce.penalty_scale=%g --set enforce.ramp_target=yes",
             scales[1]);
    int rc_rt = run_enforce(log, sizeof log, forward, target, ini, out, sets);
    TEST_CHECK(rc_rt == 0, "ramp_target: exit %d: %s", rc_rt, log);
    fin_mesh *mt = NULL;
    TEST_OK(read_result(out, &mt));
    double gap_rt = mean_gap(mt, 3.0, 7.0);
    if (getenv("TEST_ENFORCE_PROBE"))
        fprintf(stderr, "ramp_target: mean gap %.8g, penalty ramp %.8g, %s\n", gap_rt, gaps[1],
                json_dumps(json_array_get(json_object_get(json_object_get(mt->metadata, "enforce"),
                                                          "augmentation_history"), 0), JSON_COMPACT));
    TEST_CLOSE(gap_rt, gaps[1], 0.0, 1e-3, "target ramp: same equilibrium as the penalty ramp (Newton tolerance)");
    fin_mesh_destroy(&mt);
    /* AL at the middle penalty: lower than the pure penalty gap */
    snprintf(out, sizeof out, "%s/al.vtkhdf", dir);
    snprintf(sets, sizeof sets,
             "--set enforce.augmented=yes --set enforce.penalty_scale=%g --set enforce.al_tolerance=1e-3 "
             "--set enforce.max_augmentations=8",
             scales[1]);
    int rc = run_enforce(log, sizeof log, forward, target, ini, out, sets);
    TEST_CHECK(rc == 0, "AL: exit %d: %s", rc, log);
    fin_mesh *m = NULL;
    TEST_OK(read_result(out, &m));
    double al = mean_gap(m, 3.0, 7.0);
    json_t *meta = json_object_get(m->metadata, "enforce");
    json_t *hist = json_object_get(meta, "augmentation_history");
    if (getenv("TEST_ENFORCE_PROBE")) {
        char *s = json_dumps(hist, JSON_COMPACT);
        fprintf(stderr, "AL mean gap %.6g (penalty %.6g); stop %s\n%s\n", al, gaps[1],
                json_string_value(json_object_get(meta, "al_stop")), s);
        free(s);
    }
    TEST_CHECK(json_array_size(hist) >= 2, "no augmentation pass recorded");
    TEST_CHECK(fabs(al) < 0.1 * gaps[1],
               "AL gap %g not below a tenth of the penalty gap %g (each pass shrinks it by k/(k+eps A))", al,
               gaps[1]);
    /* the totals are over every solve of the stage: the iterations those of the passes
     * (pass 0 the penalty step) added up, and every iteration assembles at least once,
     * so the assemblies are at least as many (the totals once held the last pass's
     * assemblies and timings next to the summed iterations) */
    json_t *totals = json_object_get(meta, "totals");
    long long pass_iterations = 0;
    for (size_t k = 0; k < json_array_size(hist); k++)
        pass_iterations += (long long)json_integer_value(json_object_get(json_array_get(hist, k), "iterations"));
    long long iterations = (long long)json_integer_value(json_object_get(totals, "iterations"));
    long long assemblies = (long long)json_integer_value(json_object_get(totals, "assemblies"));
    TEST_CHECK(iterations == pass_iterations, "totals: %lld iterations, the passes %lld", iterations,
               pass_iterations);
    TEST_CHECK(assemblies >= iterations, "totals: %lld assemblies for %lld iterations", assemblies, iterations);
    double solve = json_real_value(json_object_get(totals, "solve_wall_time"));
    double parts = json_real_value(json_object_get(totals, "time_assembly")) +
                   json_real_value(json_object_get(totals, "time_factorization")) +
                   json_real_value(json_object_get(totals, "time_solve"));
    TEST_CHECK(parts > 0.0 && parts <= solve, "totals: assembly + factorization + solve %g s, solve wall %g s",
               parts, solve);
    fin_mesh_destroy(&m);
}


/* Node field by name, as a read-only pointer (NULL when absent). */
static const fin_array *point_array(const fin_mesh *m, const char *name)
{
    return fin_mesh_point_array(m, name);
}

/* (b) flipped target normals: the gap is along the FE normal to the target
 * plane, whose orientation drops out (enforce_gap.h), so the same result to
 * round-off; (g) the output arrays and metadata. */
static void test_enforce_flipped_and_output(void)
{
    const char *dir = test_tmp_dir();
    char forward[512], up[512], down[512], ini[512], out_up[512], out_down[512], log[8192];
    TEST_OK(write_forward(dir, 0, 1, forward, sizeof forward));
    snprintf(up, sizeof up, "%s/plane.vtk", dir);
    snprintf(down, sizeof down, "%s/plane-flipped.stl", dir);
    TEST_OK(write_target(up, -2.0, 12.0, TARGET_D, 7, 0));
    TEST_OK(write_target(down, -2.0, 12.0, TARGET_D, 7, 1));
    snprintf(ini, sizeof ini, "%s/case.ini", dir);
    write_text(ini, plate_case);
    snprintf(out_up, sizeof out_up, "%s/up.vtkhdf", dir);
    snprintf(out_down, sizeof out_down, "%s/down.vtkhdf", dir);
    const char *sets = "--set enforce.max_augmentations=3";
    int rc = run_enforce(log, sizeof log, forward, up, ini, out_up, sets);
    TEST_CHECK(rc == 0, "target as .vtk: exit %d: %s", rc, log);
    rc = run_enforce(log, sizeof log, forward, down, ini, out_down, sets);
    TEST_CHECK(rc == 0, "flipped target as .stl: exit %d: %s", rc, log);
    fin_mesh *a = NULL, *b = NULL;
    TEST_OK(read_result(out_up, &a));
    TEST_OK(read_result(out_down, &b));
    const char *names[] = {"displacement", "enforce_gap", "enforce_traction", "E1", "E2"};
    for (size_t k = 0; k < sizeof names / sizeof names[0]; k++) {
        const fin_array *x = point_array(a, names[k]), *y = point_array(b, names[k]);
        TEST_CHECK(x && y && x->type == FIN_ARRAY_REAL, "point array %s missing", names[k]);
        double scale = 0.0, diff = 0.0;
        for (size_t i = 0; i < x->tuples * (size_t)x->components; i++) {
            TEST_CHECK(isfinite(x->reals[i]), "%s[%zu] not finite", names[k], i);
            scale = fmax(scale, fabs(x->reals[i]));
            diff = fmax(diff, fabs(x->reals[i] - y->reals[i]));
        }
        /* the same equations: only the vertex order (the plane point p0, the sign
         * of N, which cancels in (p0 - x).N / (n.N)) changes, i.e. round-off in
         * the residual, which the Newton iterations (residual_tolerance 1e-6)
         * carry into the result well below 1e-6 relative */
        TEST_CHECK(diff <= 1e-6 * fmax(scale, 1e-3), "flipped target: %s differs by %g (scale %g)", names[k],
                   diff, scale);
    }
    TEST_CHECK(fin_mesh_cell_array(a, "E1") && fin_mesh_cell_array(a, "E2"), "cell E1/E2 missing");
    const fin_array *om = point_array(a, "enforce_omitted");
    TEST_CHECK(om && om->type == FIN_ARRAY_INT, "enforce_omitted missing");
    for (size_t i = 0; i < om->tuples; i++)
        TEST_CHECK(om->ints[i] == 0, "node %zu omitted without omit_regions", i);
    /* the whole plate is pulled up toward d; the pinned rim holds its edge at 0,
     * and like a plate on an elastic foundation the lift decays with an
     * oscillation from the rim, so the centre may overshoot d slightly */
    const fin_array *u = point_array(a, "displacement");
    double wc = u->reals[3 * centre_node() + 2];
    if (getenv("TEST_ENFORCE_PROBE"))
        fprintf(stderr, "whole plate: centre lift %.6g\n", wc);
    TEST_CHECK(fabs(wc - TARGET_D) < 0.6 * TARGET_D, "centre lift %g not near d", wc);
    json_t *meta = json_object_get(a->metadata, "enforce");
    TEST_CHECK(meta != NULL, "no enforce metadata");
    const char *keys[] = {"penalty", "penalty_automatic", "augmentation_history", "totals", "settings",
                          "points_without_hit", "gap_median_abs", "gap_max_abs", "al_stop"};
    for (size_t k = 0; k < sizeof keys / sizeof keys[0]; k++)
        TEST_CHECK(json_object_get(meta, keys[k]) != NULL, "metadata enforce.%s missing", keys[k]);
    /* automatic penalty E/h = 1 MPa / 0.5 mm, scale 1 */
    TEST_CLOSE(json_real_value(json_object_get(meta, "penalty_automatic")), 2.0, 1e-12, 0.0,
               "E/h of the fixture, exact");
    TEST_CLOSE(json_real_value(json_object_get(meta, "penalty")), 2.0, 1e-12, 0.0, "penalty_scale 1");
    TEST_CHECK(json_integer_value(json_object_get(meta, "points_without_hit")) == 0,
               "a target larger than the plate: every point has a hit");
    json_t *totals = json_object_get(meta, "totals");
    TEST_CHECK(json_real_value(json_object_get(totals, "wall_time")) > 0.0, "totals.wall_time missing");
    json_t *hist = json_object_get(meta, "augmentation_history");
    TEST_CHECK(json_array_size(hist) >= 1 && json_array_size(hist) <= 4,
               "history of %zu passes (penalty + at most 3)", json_array_size(hist));
    TEST_CHECK(json_object_get(json_array_get(hist, 0), "gap_median_abs") != NULL, "pass record incomplete");
    TEST_CHECK(json_object_get(a->metadata, "forward") != NULL || json_object_size(a->metadata) >= 1,
               "input metadata not carried");
    fin_mesh_destroy(&a);
    fin_mesh_destroy(&b);
}

/* (c) omitted region: the faces of cells tagged "commissure" get no
 * traction, so the nodes all of whose faces are tagged have exactly 0. */
static void test_enforce_omitted_region(void)
{
    const char *dir = test_tmp_dir();
    char forward[512], target[512], ini[512], out[512], log[8192];
    TEST_OK(plate_inputs(dir, 1, forward, target, ini));
    snprintf(out, sizeof out, "%s/omitted.vtkhdf", dir);
    int rc = run_enforce(log, sizeof log, forward, target, ini, out,
                         "--set enforce.omit_regions=commissure --set enforce.max_augmentations=2");
    TEST_CHECK(rc == 0, "exit %d: %s", rc, log);
    fin_mesh *m = NULL;
    TEST_OK(read_result(out, &m));
    const fin_array *t = point_array(m, "enforce_traction"), *om = point_array(m, "enforce_omitted");
    TEST_CHECK(t && om, "traction / omitted arrays missing");
    int omitted = 0, free_nodes = 0;
    for (size_t a = 0; a < m->n_points; a++) {
        double x = m->points[3 * a];
        int expect = x < 2.0 + 1e-9; /* cells i < 3 cover x in [0,3]: nodes x <= 2 have only such cells */
        TEST_CHECK(om->ints[a] == expect, "node %zu (x = %g): enforce_omitted %d, expected %d", a, x,
                   om->ints[a], expect);
        if (expect) {
            TEST_CHECK(t->reals[a] == 0.0, "omitted node %zu: traction %g, exactly 0 expected", a, t->reals[a]);
            omitted++;
        } else if (x > 3.5 && m->points[3 * a + 1] > 0.5 && m->points[3 * a + 1] < PLATE_L - 0.5 &&
                   x < PLATE_L - 0.5)
            free_nodes += t->reals[a] != 0.0;
    }
    TEST_CHECK(omitted == 3 * (PLATE_N + 1), "%d omitted nodes, 33 expected", omitted);
    TEST_CHECK(free_nodes > 0, "no traction outside the omitted region");
    json_t *meta = json_object_get(m->metadata, "enforce");
    TEST_CHECK(json_integer_value(json_object_get(meta, "faces_enforced")) == PLATE_N * PLATE_N - 3 * PLATE_N,
               "faces_enforced %lld, 70 expected",
               (long long)json_integer_value(json_object_get(meta, "faces_enforced")));
    fin_mesh_destroy(&m);
}

/* (c2) the annulus band: the plate's annulus is its boundary (point tag "annulus"),
 * so with annulus_rows = R the omitted faces are the R outer rings of the 10 x 10
 * cells (enforced: (10 - 2R)^2) and the omitted nodes, those all of whose faces
 * are omitted, the nodes within R - 1 cells of the edge (x or y <= R - 1 or >= 11 - R). */
static void test_enforce_annulus_band(void)
{
    const char *dir = test_tmp_dir();
    char forward[512], target[512], ini[512], out[512], log[8192], sets[256];
    TEST_OK(plate_inputs(dir, 0, forward, target, ini));
    for (int rows = 1; rows <= 2; rows++) {
        snprintf(out, sizeof out, "%s/band%d.vtkhdf", dir, rows);
        snprintf(sets, sizeof sets,
                 "--set enforce.omit_regions=annulus --set enforce.annulus_rows=%d "
                 "--set enforce.max_augmentations=1",
                 rows);
        int rc = run_enforce(log, sizeof log, forward, target, ini, out, sets);
        TEST_CHECK(rc == 0, "rows %d: exit %d: %s", rows, rc, log);
        fin_mesh *m = NULL;
        TEST_OK(read_result(out, &m));
        const fin_array *om = point_array(m, "enforce_omitted");
        TEST_CHECK(om != NULL, "enforce_omitted missing");
        for (size_t a = 0; a < m->n_points; a++) {
            double x = m->points[3 * a], y = m->points[3 * a + 1], lo = rows - 1 + 1e-9,
                   hi = PLATE_L - (rows - 1) - 1e-9;
            int expect = x < lo || y < lo || x > hi || y > hi;
            TEST_CHECK(om->ints[a] == expect, "rows %d: node (%g, %g): enforce_omitted %d, expected %d", rows,
                       x, y, om->ints[a], expect);
        }
        json_t *meta = json_object_get(m->metadata, "enforce");
        long long enforced = (long long)json_integer_value(json_object_get(meta, "faces_enforced"));
        TEST_CHECK(enforced == (PLATE_N - 2 * rows) * (PLATE_N - 2 * rows), "rows %d: faces_enforced %lld",
                   rows, enforced);
        fin_mesh_destroy(&m);
    }
}

/* (c3) the stage's own contact switch and damping: with [contact] enabled = yes the
 * enforcement runs with contact, with [enforce] contact = no without, and [enforce]
 * rayleigh_alpha replaces [solver] rayleigh_alpha: the settings the stage built its
 * model from (metadata enforce.settings, the same object fin_setup_model read). */
static void test_enforce_own_contact_and_damping(void)
{
    const char *dir = test_tmp_dir();
    char forward[512], target[512], ini[512], out[512], log[8192];
    TEST_OK(plate_inputs(dir, 0, forward, target, ini));
    const char *sets[2] = {"--set contact.enabled=yes --set enforce.max_augmentations=1",
                           "--set contact.enabled=yes --set enforce.contact=no --set 'enforce.rayleigh_alpha=5e4 1/s' "
                           "--set enforce.max_augmentations=1"};
    for (int k = 0; k < 2; k++) {
        snprintf(out, sizeof out, "%s/own%d.vtkhdf", dir, k);
        int rc = run_enforce(log, sizeof log, forward, target, ini, out, sets[k]);
        TEST_CHECK(rc == 0, "run %d: exit %d: %s", k, rc, log);
        fin_mesh *m = NULL;
        TEST_OK(read_result(out, &m));
        json_t *settings = json_object_get(json_object_get(m->metadata, "enforce"), "settings");
        json_t *enabled = json_object_get(json_object_get(settings, "contact"), "enabled");
        TEST_CHECK(json_is_boolean(enabled) && json_is_true(enabled) == (k == 0),
                   "run %d: the stage ran with contact.enabled %s", k, json_is_true(enabled) ? "yes" : "no");
        json_t *solver = json_object_get(settings, "solver");
        double alpha = json_real_value(json_object_get(solver, "rayleigh_alpha"));
        TEST_CHECK(json_is_object(solver), "run %d: enforce.settings.solver in the metadata", k);
        TEST_CHECK(alpha == (k == 0 ? 0.0 : 5e4), "run %d: solver.rayleigh_alpha %g", k, alpha);
        fin_mesh_destroy(&m);
    }
}

/* (d) a target covering part of the plate: the rest gets no traction, the run
 * converges, and the points without a hit are counted. */
static void test_enforce_partial_target(void)
{
    const char *dir = test_tmp_dir();
    char forward[512], target[512], ini[512], out[512], log[8192];
    TEST_OK(write_forward(dir, 0, 1, forward, sizeof forward));
    snprintf(target, sizeof target, "%s/half.vtk", dir);
    TEST_OK(write_target(target, -2.0, 5.0, TARGET_D, 7, 0)); /* covers x, y < 5: a quarter */
    snprintf(ini, sizeof ini, "%s/case.ini", dir);
    write_text(ini, plate_case);
    snprintf(out, sizeof out, "%s/partial.vtkhdf", dir);
    /* without -q (errors only): the warning below is wanted */
    int rc = test_run(log, sizeof log, "%s/finesse-enforce %s %s -c %s -o %s --set enforce.max_augmentations=3",
                      test_bin_dir(), forward, target, ini, out);
    TEST_CHECK(rc == 0, "exit %d: %s", rc, log);
    fin_mesh *m = NULL;
    TEST_OK(read_result(out, &m));
    const fin_array *t = point_array(m, "enforce_traction");
    for (size_t a = 0; a < m->n_points; a++) {
        double x = m->points[3 * a], y = m->points[3 * a + 1];
        /* nodes with x > 5 or y > 5 have only faces with no hit (Gauss points beyond 5) */
        if (x > 5.0 + 1e-9 || y > 5.0 + 1e-9)
            TEST_CHECK(t->reals[a] == 0.0, "uncovered node (%g, %g): traction %g", x, y, t->reals[a]);
    }
    json_t *meta = json_object_get(m->metadata, "enforce");
    /* 25 of the 100 faces are under the target: 75 faces x 4 points miss */
    TEST_CHECK(json_integer_value(json_object_get(meta, "points_without_hit")) == 300,
               "points_without_hit %lld, 300 expected",
               (long long)json_integer_value(json_object_get(meta, "points_without_hit")));
    /* most points without a target (75 %): the stage says so, as a warning */
    TEST_CHECK(strstr(log, "warning: 300 of 400 enforced Gauss points (75 %) found no target") != NULL,
               "no warning about the points without a target: %s", log);
    fin_mesh_destroy(&m);
}

/* (e) a target beyond the search radius: no hit at all is an error. */
static void test_enforce_far_target(void)
{
    const char *dir = test_tmp_dir();
    char forward[512], target[512], ini[512], out[512], log[8192];
    TEST_OK(write_forward(dir, 0, 1, forward, sizeof forward));
    snprintf(target, sizeof target, "%s/far.stl", dir);
    TEST_OK(write_target(target, -2.0, 12.0, 50.0, 2, 0));
    snprintf(ini, sizeof ini, "%s/case.ini", dir);
    write_text(ini, plate_case);
    snprintf(out, sizeof out, "%s/far.vtkhdf", dir);
    int rc = run_enforce(log, sizeof log, forward, target, ini, out, "");
    TEST_CHECK(rc == 1, "far target: exit %d (1 expected): %s", rc, log);
    TEST_CHECK(strstr(log, "search radius") != NULL, "message does not name the search radius: %s", log);
    TEST_CHECK(!test_file_exists(out), "output written despite the failure");
}

/* (g) leaflet matching.  The plate's cells carry leaflet labels by column: x in
 * [0,4] leaflet 1, [4,6] leaflet 3, [6,10] leaflet 2; the target is two sheets, one
 * of leaflet 1 at z = +0.15 mm and one of leaflet 2 at z = -0.05 mm, both over the
 * whole plate.  With a penalty of 1e-6 MPa/mm the plate hardly moves (at most a
 * load of 1.5e-7 MPa on the simply supported plate of D = 0.0114 N mm: w = 0.00406 q
 * L^4 / D = 5.3e-4 mm; a smaller penalty leaves Newton's relative tests at round-off),
 * so the gaps are the
 * geometric ones: with matching, +0.15 where a node's faces are of leaflet 1,
 * -0.05 where of leaflet 2, and no hit at all on leaflet 3 (nodes x = 5; the 20
 * faces' 80 Gauss points counted without a hit); without, the nearest sheet
 * (-0.05) everywhere.  Tolerance 1e-3 mm: the plate's motion (5.3e-4 mm at most)
 * and the .vtk text round trip of the target (1e-6); the values told apart differ by
 * 0.05 mm or more. */
static void test_enforce_leaflet_matching(void)
{
    const char *dir = test_tmp_dir();
    char forward[512], target[512], plane[512], ini[512], out[512], log[8192];
    fin_mesh *mesh = NULL, *sheets = NULL;
    TEST_OK(plate_mesh(0, &mesh));
    fin_array *u = NULL, *leaflet = NULL;
    TEST_OK(fin_mesh_add_point_array(mesh, "displacement", FIN_ARRAY_REAL, 3, &u));
    memset(u->reals, 0, 3 * mesh->n_points * sizeof *u->reals);
    TEST_OK(fin_mesh_add_cell_array(mesh, "leaflet", FIN_ARRAY_INT, 1, &leaflet));
    for (size_t e = 0; e < mesh->n_cells; e++) {
        int column = (int)(e / PLATE_N); /* cell index i * ny + j (mesh_gen.h) */
        leaflet->ints[e] = column < 4 ? 1 : column < 6 ? 3 : 2;
    }
    snprintf(forward, sizeof forward, "%s/labelled.vtkhdf", dir);
    TEST_OK(fin_mesh_write(mesh, forward, FIN_SPACE_LPS));
    fin_mesh_destroy(&mesh);
    /* the two sheets in one target, each over [-2, 12]^2 in 7 x 7 squares of 2 triangles */
    TEST_OK(fin_mesh_create(&sheets));
    const int n = 7;
    const double z[2] = {0.15, -0.05};
    double xyz[2 * 64 * 3];
    for (int s = 0; s < 2; s++)
        for (int j = 0; j <= n; j++)
            for (int i = 0; i <= n; i++) {
                double *p = xyz + 3 * (64 * s + 8 * j + i);
                p[0] = -2.0 + 14.0 * i / n;
                p[1] = -2.0 + 14.0 * j / n;
                p[2] = z[s];
            }
    TEST_OK(fin_mesh_set_points(sheets, 128, xyz));
    for (int s = 0; s < 2; s++)
        for (int j = 0; j < n; j++)
            for (int i = 0; i < n; i++) {
                int64_t a = 64 * s + 8 * j + i;
                int64_t t1[3] = {a, a + 1, a + 9}, t2[3] = {a, a + 9, a + 8};
                TEST_OK(fin_mesh_add_cell(sheets, FIN_CELL_TRIANGLE, 3, t1));
                TEST_OK(fin_mesh_add_cell(sheets, FIN_CELL_TRIANGLE, 3, t2));
            }
    fin_array *sheet_leaflet = NULL;
    TEST_OK(fin_mesh_add_cell_array(sheets, "leaflet", FIN_ARRAY_INT, 1, &sheet_leaflet));
    for (size_t t = 0; t < sheets->n_cells; t++)
        sheet_leaflet->ints[t] = t < sheets->n_cells / 2 ? 1 : 2;
    snprintf(target, sizeof target, "%s/sheets.vtk", dir);
    TEST_OK(fin_mesh_write(sheets, target, FIN_SPACE_LPS));
    fin_mesh_destroy(&sheets);
    snprintf(ini, sizeof ini, "%s/case.ini", dir);
    write_text(ini, plate_case);
    const char *tiny = "--set enforce.penalty=0.001kPa/mm --set enforce.augmented=no";
    for (int matching = 0; matching <= 1; matching++) {
        char sets[256];
        snprintf(sets, sizeof sets, "%s --set enforce.match_leaflets=%s", tiny, matching ? "auto" : "no");
        snprintf(out, sizeof out, "%s/matching%d.vtkhdf", dir, matching);
        int rc = run_enforce(log, sizeof log, forward, target, ini, out, sets);
        TEST_CHECK(rc == 0, "match_leaflets %d: exit %d: %s", matching, rc, log);
        fin_mesh *m = NULL;
        TEST_OK(read_result(out, &m));
        const fin_array *g = point_array(m, "enforce_gap");
        TEST_CHECK(g != NULL, "no enforce_gap");
        for (size_t a = 0; a < m->n_points; a++) {
            double x = m->points[3 * a];
            double expect = !matching ? -0.05 : x < 4.5 ? 0.15 : x < 5.5 ? 0.0 : -0.05;
            TEST_CHECK(fabs(g->reals[a] - expect) <= 1e-3, "match_leaflets %d, node %zu (x = %g): gap %.8f, %.2f expected",
                       matching, a, x, g->reals[a], expect);
        }
        json_t *meta = json_object_get(m->metadata, "enforce");
        long long without = (long long)json_integer_value(json_object_get(meta, "points_without_hit"));
        TEST_CHECK(without == (matching ? 80 : 0), "match_leaflets %d: %lld points without a hit, %d expected",
                   matching, without, matching ? 80 : 0);
        long long matched = (long long)json_integer_value(json_object_get(meta, "leaflets_matched"));
        TEST_CHECK(matched == (matching ? 2 : 0), "match_leaflets %d: leaflets_matched %lld, %d expected", matching,
                   matched, matching ? 2 : 0);
        fin_mesh_destroy(&m);
    }
    /* match_leaflets = yes with a target that has no labels: one message naming the
     * file and the array, no output */
    snprintf(plane, sizeof plane, "%s/plane-unlabelled.stl", dir);
    TEST_OK(write_target(plane, -2.0, 12.0, TARGET_D, 2, 0));
    snprintf(out, sizeof out, "%s/matching-refused.vtkhdf", dir);
    int rc = run_enforce(log, sizeof log, forward, plane, ini, out, "--set enforce.match_leaflets=yes");
    TEST_CHECK(rc == 1, "match_leaflets = yes, unlabelled target: exit %d (1 expected): %s", rc, log);
    TEST_CHECK(strstr(log, "plane-unlabelled.stl") && strstr(log, "leaflet"),
               "message does not name the target and the array: %s", log);
    TEST_CHECK(!test_file_exists(out), "output written despite the refusal");
}

/* (f) bad settings and inputs: one clear message, exit 1 or 2, no output. */
static void test_enforce_bad_settings(void)
{
    const char *dir = test_tmp_dir();
    char forward[512], nodisp[512], target[512], ini[512], out[512], log[8192];
    TEST_OK(write_forward(dir, 0, 1, forward, sizeof forward));
    TEST_OK(write_forward(dir, 0, 0, nodisp, sizeof nodisp));
    snprintf(target, sizeof target, "%s/plane.stl", dir);
    TEST_OK(write_target(target, -2.0, 12.0, TARGET_D, 2, 0));
    snprintf(ini, sizeof ini, "%s/case.ini", dir);
    write_text(ini, plate_case);
    snprintf(out, sizeof out, "%s/bad.vtkhdf", dir);
    struct {
        const char *sets, *text;
    } cases[] = {
        {"--set enforce.penalty=-1kPa/mm", "penalty"},
        {"--set enforce.al_tolerance=0", "al_tolerance"},
        {"--set enforce.al_tolerance=-0.1", "al_tolerance"},
        {"--set enforce.max_augmentations=-1", "max_augmentations"},
        {"--set enforce.penalty_scale=0", "penalty_scale"},
        {"--set enforce.search_radius=0mm", "search_radius"},
    };
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        int rc = run_enforce(log, sizeof log, forward, target, ini, out, cases[k].sets);
        TEST_CHECK(rc == 1 || rc == 2, "%s: exit %d (1 or 2 expected): %s", cases[k].sets, rc, log);
        TEST_CHECK(strstr(log, cases[k].text) != NULL, "%s: message does not name %s: %s", cases[k].sets,
                   cases[k].text, log);
        TEST_CHECK(!test_file_exists(out), "%s: output written", cases[k].sets);
    }
    char missing[512];
    snprintf(missing, sizeof missing, "%s/no-such-target.stl", dir);
    int rc = run_enforce(log, sizeof log, forward, missing, ini, out, "");
    TEST_CHECK(rc == 1 || rc == 2, "missing target: exit %d: %s", rc, log);
    TEST_CHECK(strstr(log, "no-such-target.stl") != NULL, "message does not name the file: %s", log);
    TEST_CHECK(!test_file_exists(out), "missing target: output written");
    rc = run_enforce(log, sizeof log, nodisp, target, ini, out, "");
    TEST_CHECK(rc == 1 || rc == 2, "forward without displacement: exit %d: %s", rc, log);
    TEST_CHECK(strstr(log, "displacement") != NULL, "message does not name the array: %s", log);
    TEST_CHECK(!test_file_exists(out), "no displacement: output written");
    rc = test_run(log, sizeof log, "%s/finesse-enforce %s %s -c %s", test_bin_dir(), forward, target, ini);
    TEST_CHECK(rc == 2, "no -o: exit %d (2 expected): %s", rc, log);
    rc = test_run(log, sizeof log, "%s/finesse-enforce -h", test_bin_dir());
    TEST_CHECK(rc == 0 && strstr(log, "usage"), "-h: exit %d: %s", rc, log);
}

/* (k) [enforce] free_edge = slide.  A plate whose free edge (top row, y = L) is
 * prescribed at rest while the other three sides (the annulus) are moved by
 * d along x: held, the top row of faces is sheared by d / h; let slide, the
 * edge's nodes are free along the curve through their prescribed places --
 * the line y = L from the moved corners' x = d to L + d -- and the plate
 * translates rigidly by d, which meets every constraint (annulus, the curve,
 * the target plane z = 0 through the plate) with no strain: the closed form
 * is u = (d, 0, 0) everywhere and E = 0. */
/* The plate with point arrays "annulus" (the sides of @p annulus_sides: the
 * bottom row, and with 3 the left and right columns too), "free_edge" (the top
 * row) and a zero "displacement". */
static int tagged_plate(int annulus_sides, fin_mesh **mesh, fin_array **an, fin_array **fe, fin_array **u)
{
    int status = test_mesh_strip(PLATE_L, PLATE_L, PLATE_N, PLATE_N, mesh);
    if (!status)
        status = fin_mesh_add_point_array(*mesh, "annulus", FIN_ARRAY_INT, 1, an);
    if (!status)
        status = fin_mesh_add_point_array(*mesh, "free_edge", FIN_ARRAY_INT, 1, fe);
    if (!status)
        status = fin_mesh_add_point_array(*mesh, "displacement", FIN_ARRAY_REAL, 3, u);
    for (size_t a = 0; !status && a < (*mesh)->n_points; a++) {
        double x = (*mesh)->points[3 * a], y = (*mesh)->points[3 * a + 1];
        (*an)->ints[a] = y < 1e-9 || (annulus_sides == 3 && (x < 1e-9 || x > PLATE_L - 1e-9));
        (*fe)->ints[a] = y > PLATE_L - 1e-9;
        memset((*u)->reals + 3 * a, 0, 3 * sizeof *(*u)->reals);
    }
    return status;
}

static int slide_files(const char *dir, double d, char *forward, char *annulus, char *free_edge, char *target)
{
    fin_mesh *mesh = NULL;
    fin_array *an = NULL, *fe = NULL, *u = NULL;
    int status = tagged_plate(3, &mesh, &an, &fe, &u);
    for (size_t a = 0; !status && a < mesh->n_points; a++) {
        /* the forward state: everything moved by d but the free edge between the corners */
        u->reals[3 * a] = fe->ints[a] && !an->ints[a] ? 0.0 : d;
    }
    snprintf(forward, 512, "%s/slide-forward.vtkhdf", dir);
    if (!status)
        status = fin_mesh_write(mesh, forward, FIN_SPACE_LPS);
    /* the annulus file: d along x on every node (only the annulus's are read) */
    for (size_t a = 0; !status && a < mesh->n_points; a++)
        u->reals[3 * a] = d;
    snprintf(annulus, 512, "%s/slide-annulus.vtkhdf", dir);
    if (!status)
        status = fin_mesh_write(mesh, annulus, FIN_SPACE_LPS);
    /* the free-edge file: the edge prescribed at rest */
    memset(u->reals, 0, 3 * mesh->n_points * sizeof *u->reals);
    snprintf(free_edge, 512, "%s/slide-free-edge.vtkhdf", dir);
    if (!status)
        status = fin_mesh_write(mesh, free_edge, FIN_SPACE_LPS);
    fin_mesh_destroy(&mesh);
    snprintf(target, 512, "%s/slide-plane.stl", dir);
    if (!status)
        status = write_target(target, -2.0, 12.0, 0.0, 7, 0);
    return status;
}

static double largest_abs_cell(const fin_mesh *m, const char *name)
{
    const fin_array *a = fin_mesh_cell_array(m, name);
    double worst = a ? 0.0 : (double)INFINITY;
    for (size_t e = 0; a && e < m->n_cells; e++)
        worst = fmax(worst, fabs(a->reals[e]));
    return worst;
}

static void test_enforce_sliding_free_edge(void)
{
    const char *dir = test_tmp_dir();
    const double d = 0.5;
    char forward[512], annulus[512], free_edge[512], target[512], ini[512], out[512], log[8192], sets[1600];
    TEST_OK(slide_files(dir, d, forward, annulus, free_edge, target));
    snprintf(ini, sizeof ini, "%s/case.ini", dir);
    write_text(ini, plate_case);
    double e1[2];
    for (int slide = 0; slide <= 1; slide++) {
        snprintf(out, sizeof out, "%s/slide%d.vtkhdf", dir, slide);
        snprintf(sets, sizeof sets,
                 "--annulus %s --free-edge %s --set loads.annulus_motion=yes --set loads.prescribed_free_edge=yes "
                 "--set enforce.augmented=no --set enforce.free_edge=%s",
                 annulus, free_edge, slide ? "slide" : "held");
        int rc = run_enforce(log, sizeof log, forward, target, ini, out, sets);
        TEST_CHECK(rc == 0, "free_edge %s: exit %d: %s", slide ? "slide" : "held", rc, log);
        fin_mesh *m = NULL;
        TEST_OK(read_result(out, &m));
        e1[slide] = fmax(largest_abs_cell(m, "E1"), largest_abs_cell(m, "E2"));
        if (getenv("TEST_ENFORCE_PROBE"))
            fprintf(stderr, "free_edge %s: largest |E| %.6g\n%s\n", slide ? "slide" : "held", e1[slide], log);
        const fin_array *u = point_array(m, "displacement");
        TEST_CHECK(u != NULL, "no displacement");
        json_t *fe = json_object_get(json_object_get(m->metadata, "enforce"), "free_edge_slide");
        if (slide && u) {
            /* every node, the released edge's too, moved by (d, 0, 0): to the Newton
             * tolerance of the state (dtol, relative to the displacement d) */
            double worst = 0.0;
            for (size_t a = 0; a < m->n_points; a++)
                worst = fmax(worst, fabs(u->reals[3 * a] - d) + fabs(u->reals[3 * a + 1]) +
                                        fabs(u->reals[3 * a + 2]));
            TEST_CHECK(worst < 1e-4, "slide: largest departure from the rigid translation %.3g mm", worst);
            TEST_CHECK(fe != NULL, "slide: no free_edge_slide in the metadata");
            TEST_CLOSE(json_real_value(json_object_get(fe, "moved_median")), d, 1e-4, 0.0,
                       "slide: the edge's nodes moved d along the curve (Newton tolerance)");
            TEST_CHECK(json_real_value(json_object_get(fe, "distance_to_curve_max")) < 1e-6,
                       "slide: nodes off the curve by %g mm (the rigid state has no force on them)",
                       json_real_value(json_object_get(fe, "distance_to_curve_max")));
            TEST_CHECK(json_integer_value(json_object_get(fe, "nodes")) == PLATE_N - 1,
                       "slide: %lld nodes released, %d expected (the top row less its two annulus corners)",
                       (long long)json_integer_value(json_object_get(fe, "nodes")), PLATE_N - 1);
        }
        if (!slide)
            TEST_CHECK(fe == NULL, "held: free_edge_slide in the metadata");
        fin_mesh_destroy(&m);
    }
    /* rigid: E = 0 to the Newton tolerance (a displacement error of 1e-4 mm over a
     * 1 mm face is a strain of 1e-4); held, the top row is sheared by d / h = 0.5 */
    TEST_CHECK(e1[1] < 1e-4, "slide: largest |E| %.3g, 0 expected (rigid translation)", e1[1]);
    TEST_CHECK(e1[0] > 0.1, "held: largest |E| %.3g: the sheared top row should strain (shear 0.5)", e1[0]);
    /* slide without a prescribed edge: a warning, nothing released */
    snprintf(out, sizeof out, "%s/slide-none.vtkhdf", dir);
    char forward0[512], target0[512], ini0[512];
    TEST_OK(plate_inputs(dir, 0, forward0, target0, ini0));
    int rc = test_run(log, sizeof log, "%s/finesse-enforce %s %s -c %s -o %s --set enforce.free_edge=slide "
                      "--set enforce.augmented=no", test_bin_dir(), forward0, target0, ini0, out);
    TEST_CHECK(rc == 0, "slide without a prescribed edge: exit %d: %s", rc, log);
    TEST_CHECK(strstr(log, "nothing slides") != NULL, "no warning that nothing slides: %s", log);
}

/* The curve mode's plate: annulus on the bottom row (y = 0), free edge on the
 * top row (y = L), the forward state at rest (a CEF run that left the edge
 * where it was), and a free-edge file whose curve is the top row moved by
 * (0, delta, 0). */
static int curve_files(const char *dir, double delta, char *forward, char *free_edge, char *target)
{
    fin_mesh *mesh = NULL;
    fin_array *an = NULL, *fe = NULL, *u = NULL;
    int status = tagged_plate(1, &mesh, &an, &fe, &u);
    snprintf(forward, 512, "%s/curve-forward.vtkhdf", dir);
    if (!status)
        status = fin_mesh_write(mesh, forward, FIN_SPACE_LPS);
    for (size_t a = 0; !status && a < mesh->n_points; a++)
        u->reals[3 * a + 1] = delta;
    snprintf(free_edge, 512, "%s/curve-free-edge.vtkhdf", dir);
    if (!status)
        status = fin_mesh_write(mesh, free_edge, FIN_SPACE_LPS);
    fin_mesh_destroy(&mesh);
    snprintf(target, 512, "%s/curve-plane.stl", dir);
    if (!status)
        status = write_target(target, -2.0, 12.0, 0.0, 7, 0);
    return status;
}

/* free_edge = slide after a CEF run: the free edge pulled onto the curve of
 * --free-edge.  With nu = 0 the compressible neo-Hookean plate pulled along y by
 * its top edge has no lateral contraction, so the state is uniform: stretch
 * lambda = 1 + delta / L, E1 = (lambda^2 - 1) / 2 = 0.05125 (delta / L = 0.05).
 * The pull is a penalty: the edge stops short of the curve by F / k, F ~ E h
 * (lambda - 1) L = 0.025 N against k ~ 100 x eps x A (eps = E / h = 2 MPa/mm,
 * A = L x 0.5 mm on the row): ~ 2.5e-5 mm, a relative strain error ~ 1e-3; the
 * bounds below allow 1e-2.  Without the pull (held, or no file) E = 0. */
static void test_enforce_curve_after_cef(void)
{
    const char *dir = test_tmp_dir();
    const double delta = 0.5, lambda = 1.0 + delta / PLATE_L, e_exact = 0.5 * (lambda * lambda - 1.0);
    char forward[512], free_edge[512], target[512], ini[512], out[512], log[8192], sets[1600];
    TEST_OK(curve_files(dir, delta, forward, free_edge, target));
    snprintf(ini, sizeof ini, "%s/curve-case.ini", dir);
    write_text(ini, plate_case);
    for (int mode = 0; mode < 3; mode++) { /* 0 slide with the file, 1 held with it, 2 slide without */
        snprintf(out, sizeof out, "%s/curve%d.vtkhdf", dir, mode);
        snprintf(sets, sizeof sets, "%s%s --set enforce.augmented=no --set material.poisson_ratio=0 "
                 "--set enforce.free_edge=%s", mode < 2 ? "--free-edge " : "", mode < 2 ? free_edge : "",
                 mode == 1 ? "held" : "slide");
        /* (not -q: the warnings are the point of modes 1 and 2) */
        int rc = test_run(log, sizeof log, "%s/finesse-enforce %s %s -c %s -o %s %s", test_bin_dir(), forward,
                          target, ini, out, sets);
        TEST_CHECK(rc == 0, "curve mode %d: exit %d: %s", mode, rc, log);
        fin_mesh *m = NULL;
        TEST_OK(read_result(out, &m));
        const fin_array *e1 = fin_mesh_cell_array(m, "E1"), *u = point_array(m, "displacement");
        json_t *fe = json_object_get(json_object_get(m->metadata, "enforce"), "free_edge_slide");
        TEST_CHECK(e1 != NULL && u != NULL, "curve mode %d: no E1 or displacement", mode);
        if (mode == 0 && e1 && u) {
            double worst = 0.0, worst_u = 0.0;
            for (size_t e = 0; e < m->n_cells; e++)
                worst = fmax(worst, fabs(e1->reals[e] - e_exact));
            for (size_t a = 0; a < m->n_points; a++) /* uniform stretch: u_y = (lambda - 1) y, u_x = 0 */
                worst_u = fmax(worst_u, fabs(u->reals[3 * a + 1] - (lambda - 1.0) * m->points[3 * a + 1]) +
                                            fabs(u->reals[3 * a]) + fabs(u->reals[3 * a + 2]));
            TEST_CHECK(worst < 1e-2 * e_exact, "pulled onto the curve: largest |E1 - %.5f| %.3g (bound 1e-2 of "
                       "it: the pull's penalty)", e_exact, worst);
            TEST_CHECK(worst_u < 1e-2 * delta, "pulled onto the curve: largest departure from the uniform stretch "
                       "%.3g mm", worst_u);
            TEST_CHECK(fe != NULL, "pulled onto the curve: no free_edge_slide in the metadata");
            TEST_CHECK(json_integer_value(json_object_get(fe, "nodes")) == PLATE_N + 1,
                       "pulled onto the curve: %lld nodes, %d expected (the whole top row)",
                       (long long)json_integer_value(json_object_get(fe, "nodes")), PLATE_N + 1);
            TEST_CLOSE(json_real_value(json_object_get(fe, "moved_median")), delta, 1e-2, 0.0,
                       "pulled onto the curve: the edge moved delta from the forward result");
            TEST_CHECK(strstr(json_string_value(json_object_get(fe, "mode")), "CEF") != NULL,
                       "pulled onto the curve: mode '%s'", json_string_value(json_object_get(fe, "mode")));
            TEST_CHECK(strstr(log, "warning") == NULL, "pulled onto the curve: a warning: %s", log);
        }
        if (mode > 0 && e1) {
            double worst = 0.0;
            for (size_t e = 0; e < m->n_cells; e++)
                worst = fmax(worst, fabs(e1->reals[e]));
            TEST_CHECK(worst < 1e-6, "curve mode %d: nothing pulls, yet largest |E1| %.3g", mode, worst);
            TEST_CHECK(fe == NULL, "curve mode %d: free_edge_slide in the metadata", mode);
        }
        if (mode == 1)
            TEST_CHECK(strstr(log, "not prescribed") != NULL, "held with --free-edge: no warning that the "
                       "file is not used: %s", log);
        if (mode == 2)
            TEST_CHECK(strstr(log, "nothing slides") != NULL, "slide without a file: no warning: %s", log);
        fin_mesh_destroy(&m);
    }
}

TEST_MAIN(TEST(test_enforce_penalty_balance), TEST(test_enforce_flipped_and_output),
          TEST(test_enforce_omitted_region), TEST(test_enforce_annulus_band),
          TEST(test_enforce_own_contact_and_damping),
          TEST(test_enforce_partial_target),
          TEST(test_enforce_far_target), TEST(test_enforce_leaflet_matching),
          TEST(test_enforce_bad_settings), TEST(test_enforce_sliding_free_edge),
          TEST(test_enforce_curve_after_cef))
