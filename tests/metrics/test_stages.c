/* test_stages.c: finesse-bldm and finesse-strain from the command line.
 *
 * Inputs with closed-form answers are written to a scratch folder:
 *   - a quad grid at z = 0 displaced by u = (0, 0, 0.2) against the same grid
 *     as a triangle target at z = 0: every distance is 0.2 mm (BLDM, forward,
 *     backward, point-to-surface, Hausdorff), to rounding (1e-12);
 *   - a uniaxial stretch lambda = 1.1 of a distorted grid: E1 = (1.21 - 1)/2
 *     = 0.105, E2 = 0 in every cell and node (1e-12).
 * Then the JSON keys other tools rely on, the upstream metadata carried
 * forward, the error against a truth (same mesh and a different mesh), and
 * bad inputs: exit status 1 or 2, one clear message, no output file.
 */
#include "fileio.h"
#include "log.h"
#include "mesh.h"
#include "surface_io.h"
#include "test.h"

#include <jansson.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

static fin_mesh *grid(int n, int quads, double jitter)
{
    fin_mesh *m = NULL;
    fin_mesh_create(&m);
    double xyz[3 * 400];
    for (int j = 0; j < n; j++)
        for (int i = 0; i < n; i++) {
            double dx = 0, dy = 0;
            if (jitter > 0 && i > 0 && j > 0 && i < n - 1 && j < n - 1)
                dx = jitter * sin(7.0 * i + 3.0 * j), dy = jitter * cos(5.0 * i - 2.0 * j);
            xyz[3 * (j * n + i)] = i + dx, xyz[3 * (j * n + i) + 1] = j + dy, xyz[3 * (j * n + i) + 2] = 0;
        }
    fin_mesh_set_points(m, (size_t)(n * n), xyz);
    test_grid_cells(m, n, quads);
    return m;
}

/* Region tags: leaflet 1 for x < 4.5, 2 beyond; belly in the middle. */
static void tag(fin_mesh *m)
{
    fin_array *leaflet, *belly;
    fin_mesh_add_cell_array(m, "leaflet", FIN_ARRAY_INT, 1, &leaflet);
    fin_mesh_add_cell_array(m, "belly", FIN_ARRAY_INT, 1, &belly);
    for (size_t c = 0; c < m->n_cells; c++) {
        double x = m->points[3 * fin_mesh_cell_points(m, c)[0]];
        leaflet->ints[c] = x < 4.5 ? 1 : 2;
        belly->ints[c] = x > 2.5 && x < 6.5;
    }
}

static double number(json_t *root, const char *path)
{
    char copy[256];
    snprintf(copy, sizeof copy, "%s", path);
    json_t *node = root;
    for (char *key = strtok(copy, "/"); key && node; key = strtok(NULL, "/"))
        node = json_object_get(node, key);
    return json_is_number(node) ? json_number_value(node) : (double)NAN;
}

static char out[8192];

/* The bad inputs both stages must refuse: DIR/empty.vtk (no points) and DIR/nan.vtk
 * (a NaN displacement); their paths go to @p empty and @p nan_path (@p size bytes each). */
static void write_bad_inputs(const char *dir, char *empty, char *nan_path, size_t size)
{
    snprintf(empty, size, "%s", test_write_file_in(dir, "empty.vtk",
                                                   "# vtk DataFile Version 4.2\nempty\nASCII\nDATASET POLYDATA\n"
                                                   "POINTS 0 double\nPOLYGONS 0 0\n", 0));
    snprintf(nan_path, size, "%s", test_write_file_in(dir, "nan.vtk",
                                                      "# vtk DataFile Version 4.2\nnan\nASCII\nDATASET POLYDATA\n"
                                                      "POINTS 3 double\n0 0 0 1 0 0 0 1 0\nPOLYGONS 1 4\n3 0 1 2\n"
                                                      "POINT_DATA 3\nVECTORS displacement double\n0 0 0 nan 0 0 0 0 0\n",
                                                      0));
}

static void test_bldm_stage(void)
{
    const char *dir = test_tmp_dir(), *bin = test_bin_dir();
    char fe_path[512], target_path[512], result[512], summary[512];
    snprintf(fe_path, sizeof fe_path, "%s/fe.vtkhdf", dir);
    snprintf(target_path, sizeof target_path, "%s/target.vtk", dir);
    snprintf(result, sizeof result, "%s/bldm.vtkhdf", dir);
    snprintf(summary, sizeof summary, "%s/bldm.json", dir);
    fin_mesh *fe = grid(10, 1, 0), *target = grid(10, 0, 0);
    tag(fe);
    fin_array *u;
    TEST_OK(fin_mesh_add_point_array(fe, "displacement", FIN_ARRAY_REAL, 3, &u));
    for (size_t i = 0; i < fe->n_points; i++)
        u->reals[3 * i + 2] = 0.2;
    TEST_OK(fin_mesh_write(fe, fe_path, FIN_SPACE_LPS));
    TEST_OK(fin_mesh_write(target, target_path, FIN_SPACE_LPS));
    fin_mesh_destroy(&fe);
    fin_mesh_destroy(&target);
    int rc = test_run(out, sizeof out, "%s/finesse-bldm %s %s -o %s --json %s -q", bin, fe_path, target_path, result,
                      summary);
    TEST_CHECK(rc == 0, "finesse-bldm exit %d: %s", rc, out);
    fin_mesh *r = NULL;
    TEST_OK(fin_mesh_read(result, &r));
    fin_array *b = fin_mesh_point_array(r, "bldm"), *d = fin_mesh_point_array(r, "distance_to_target");
    TEST_CHECK(b && d && fin_mesh_point_array(r, "d_forward") && fin_mesh_point_array(r, "d_backward"), "arrays");
    TEST_CHECK(!fin_mesh_point_array(r, "displacement"), "output is at the current positions");
    fin_array *ref = fin_mesh_point_array(r, "reference_position");
    TEST_CHECK(ref && ref->components == 3, "reference positions kept (reference_position)");
    for (size_t i = 0; i < r->n_points; i++) {
        TEST_CLOSE(r->points[3 * i + 2], 0.2, 1e-15, 0, "points = X + u");
        if (ref)
            TEST_CLOSE(ref->reals[3 * i + 2], 0.0, 0, 0, "reference_position = X (the grid at z = 0)");
        TEST_CLOSE(b->reals[i], 0.2, 1e-12, 0, "parallel planes 0.2 apart");
        TEST_CLOSE(d->reals[i], 0.2, 1e-12, 0, "parallel planes 0.2 apart");
    }
    TEST_CHECK(json_object_get(r->metadata, "bldm"), "run recorded in metadata");
    fin_mesh_destroy(&r);
    json_error_t error;
    json_t *j = json_load_file(summary, 0, &error);
    TEST_CHECK(j, "summary parses: %s", error.text);
    static const char *keys[] = {"bldm/median", "bldm/q25", "bldm/q75", "bldm/p95", "bldm/max", "bldm/mean",
                                 "distance/median", "distance/q75", "distance/target_to_fe/max", "hausdorff",
                                 "regions/leaflet_1/bldm/median", "regions/leaflet_2/bldm/q75",
                                 "regions/belly/distance/median"};
    for (size_t k = 0; k < sizeof keys / sizeof keys[0]; k++)
        TEST_CLOSE(number(j, keys[k]), 0.2, 1e-12, 0, keys[k]);
    TEST_CHECK(number(j, "counts/fe_nodes") == 100 && number(j, "counts/target_cells") == 162, "counts");
    json_decref(j);

    /* bad inputs: nothing written */
    char empty[512], nan_path[512], bad_out[512];
    snprintf(bad_out, sizeof bad_out, "%s/bad.vtkhdf", dir);
    write_bad_inputs(dir, empty, nan_path, sizeof empty);
    rc = test_run(out, sizeof out, "%s/finesse-bldm %s %s -o %s", bin, empty, target_path, bad_out);
    TEST_CHECK(rc == 1 && strstr(out, "error") && !test_file_exists(bad_out), "empty FE: exit %d: %s", rc, out);
    rc = test_run(out, sizeof out, "%s/finesse-bldm %s %s -o %s", bin, fe_path, nan_path, bad_out);
    TEST_CHECK(rc == 1 && strstr(out, "nan.vtk") && !test_file_exists(bad_out), "NaN target: exit %d: %s", rc, out);
    rc = test_run(out, sizeof out, "%s/finesse-bldm %s %s/missing.vtk -o %s", bin, fe_path, dir, bad_out);
    TEST_CHECK(rc == 1 && strstr(out, "missing.vtk") && !test_file_exists(bad_out), "missing: exit %d: %s", rc, out);
    TEST_RUN_EXPECT(out, sizeof out, 2, "-o", "%s/finesse-bldm %s %s", bin, fe_path, target_path);
    rc = test_run(out, sizeof out, "%s/finesse-bldm %s %s -o %s --bogus", bin, fe_path, target_path, bad_out);
    TEST_CHECK(rc == 2 && strstr(out, "--bogus") && !test_file_exists(bad_out), "bad option: exit %d: %s", rc, out);
    TEST_RUN_EXPECT(out, sizeof out, 0, "usage", "%s/finesse-bldm -h", bin);
}

static void test_bldm_stage_real_valve(void)
{
    char ref[512], tgt[512];
    if (!test_shared_data_copy("texas-trivalve-1.1/healthy/reference.vtk", ref, sizeof ref) ||
        !test_shared_data_copy("texas-trivalve-1.1/healthy/target.vtk", tgt, sizeof tgt))
        return;
    char result[512], summary[512];
    snprintf(result, sizeof result, "%s/valve.vtkhdf", test_tmp_dir());
    snprintf(summary, sizeof summary, "%s/valve.json", test_tmp_dir());
    int rc = test_run(out, sizeof out, "%s/finesse-bldm %s %s -o %s --json %s -q", test_bin_dir(), ref, tgt, result,
                      summary);
    TEST_CHECK(rc == 0, "exit %d: %s", rc, out);
    json_t *j = json_load_file(summary, 0, NULL);
    TEST_CHECK(j, "summary");
    double median = number(j, "bldm/median"), h = number(j, "hausdorff"), dmax = number(j, "distance/max");
    json_decref(j);
    TEST_CHECK(median > 0 && median <= h && dmax <= h, "median %g <= Hausdorff %g, max distance %g", median, h, dmax);
}

static void write_strain_inputs(const char *dir, double lambda)
{
    char path[512];
    fin_mesh *m = grid(10, 1, 0.2);
    tag(m);
    snprintf(path, sizeof path, "%s/reference.vtkhdf", dir);
    fin_mesh_write(m, path, FIN_SPACE_LPS);
    /* a stage result: reference points + displacement, with upstream metadata */
    fin_array *u;
    fin_mesh_add_point_array(m, "displacement", FIN_ARRAY_REAL, 3, &u);
    for (size_t i = 0; i < m->n_points; i++)
        u->reals[3 * i] = (lambda - 1) * m->points[3 * i];
    fin_mesh_set_metadata(m, "enforce", json_pack("{s:f, s:i, s:i, s:{s:f}}", "wall_s", 12.5, "steps", 10,
                                                  "iterations", 42, "timings", "assembly_s", 3.0));
    snprintf(path, sizeof path, "%s/result.vtkhdf", dir);
    fin_mesh_write(m, path, FIN_SPACE_LPS);
    /* a plain surface with the deformed positions */
    fin_mesh_remove_point_array(m, "displacement");
    for (size_t i = 0; i < m->n_points; i++)
        m->points[3 * i] *= lambda;
    snprintf(path, sizeof path, "%s/deformed.vtk", dir);
    fin_mesh_write(m, path, FIN_SPACE_LPS);
    fin_mesh_destroy(&m);
    /* a different (triangle) mesh of the same plate under the same stretch: a truth on another mesh */
    m = grid(7, 0, 0);
    for (size_t i = 0; i < 3 * m->n_points; i++)
        m->points[i] *= 1.5; /* 7 nodes over 9 mm */
    fin_mesh_add_point_array(m, "displacement", FIN_ARRAY_REAL, 3, &u);
    for (size_t i = 0; i < m->n_points; i++)
        u->reals[3 * i] = (lambda - 1) * m->points[3 * i];
    snprintf(path, sizeof path, "%s/truth_other.vtkhdf", dir);
    fin_mesh_write(m, path, FIN_SPACE_LPS);
    fin_mesh_destroy(&m);
}

static void test_strain_stage(void)
{
    const char *dir = test_tmp_dir(), *bin = test_bin_dir();
    write_strain_inputs(dir, 1.1);
    char result[512], summary[512];
    snprintf(result, sizeof result, "%s/strain.vtkhdf", dir);
    snprintf(summary, sizeof summary, "%s/strain.json", dir);
    int rc = test_run(out, sizeof out, "%s/finesse-strain - %s/result.vtkhdf -o %s --json %s --truth %s/result.vtkhdf -q",
                      bin, dir, result, summary, dir);
    TEST_CHECK(rc == 0, "finesse-strain exit %d: %s", rc, out);
    fin_mesh *r = NULL;
    TEST_OK(fin_mesh_read(result, &r));
    static const char *cells[] = {"E1", "E2", "area_ratio", "E1_direction", "E2_direction", "E1_gauss", "E1_error"};
    for (size_t k = 0; k < sizeof cells / sizeof cells[0]; k++)
        TEST_CHECK(fin_mesh_cell_array(r, cells[k]), "cell array %s", cells[k]);
    fin_array *pE1 = fin_mesh_point_array(r, "E1");
    TEST_CHECK(pE1 && fin_mesh_point_array(r, "E2") && fin_mesh_point_array(r, "E1_error"), "point arrays");
    for (size_t i = 0; i < r->n_points; i++)
        TEST_CLOSE(pE1->reals[i], 0.105, 1e-12, 0, "uniaxial 1.1: (1.21 - 1)/2");
    fin_mesh_destroy(&r);
    json_t *j = json_load_file(summary, 0, NULL);
    TEST_CHECK(j, "summary parses");
    TEST_CLOSE(number(j, "E1/median"), 0.105, 1e-12, 0, "E1 median");
    TEST_CLOSE(number(j, "E1/q25"), 0.105, 1e-12, 0, "E1 q25");
    TEST_CLOSE(number(j, "E2/q75"), 0.0, 1e-12, 0, "E2");
    TEST_CLOSE(number(j, "area_ratio/median"), 1.1, 1e-12, 0, "area ratio");
    TEST_CLOSE(number(j, "regions/leaflet_1/E1/median"), 0.105, 1e-12, 0, "region E1");
    TEST_CLOSE(number(j, "regions/belly/E1/q75"), 0.105, 1e-12, 0, "region E1");
    TEST_CLOSE(number(j, "error/median_abs"), 0.0, 1e-15, 0, "truth = itself");
    TEST_CLOSE(number(j, "error/within_0.03"), 1.0, 0, 0, "all within");
    TEST_CLOSE(number(j, "regions/leaflet_2/error/p95_abs"), 0.0, 1e-15, 0, "region error");
    TEST_CLOSE(number(j, "upstream_run/wall_s"), 12.5, 0, 0, "upstream wall time carried");
    TEST_CLOSE(number(j, "upstream_run/steps"), 10, 0, 0, "upstream steps");
    TEST_CLOSE(number(j, "upstream_run/iterations"), 42, 0, 0, "upstream iterations");
    TEST_CLOSE(number(j, "upstream_run/timings/assembly_s"), 3.0, 0, 0, "upstream timings");
    TEST_CLOSE(number(j, "upstream/enforce/steps"), 10, 0, 0, "whole upstream metadata");
    json_decref(j);

    /* two files with the same topology; a truth on another mesh (constant strain: interpolation exact) */
    rc = test_run(out, sizeof out, "%s/finesse-strain %s/reference.vtkhdf %s/deformed.vtk -o %s --json %s --truth %s/truth_other.vtkhdf -q",
                  bin, dir, dir, result, summary, dir);
    TEST_CHECK(rc == 0, "two-file mode exit %d: %s", rc, out);
    j = json_load_file(summary, 0, NULL);
    TEST_CLOSE(number(j, "E1/median"), 0.105, 1e-12, 0, "E1 from two files");
    TEST_CLOSE(number(j, "error/max_abs"), 0.0, 1e-12, 0, "mapped truth of a homogeneous stretch");
    TEST_CLOSE(number(j, "error/map_distance_max"), 0.0, 1e-12, 0, "same plate: mapping distance 0");
    json_decref(j);

    /* bad inputs */
    char bad_out[512];
    snprintf(bad_out, sizeof bad_out, "%s/bad.vtkhdf", dir);
    rc = test_run(out, sizeof out, "%s/finesse-strain %s/truth_other.vtkhdf %s/deformed.vtk -o %s", bin, dir, dir, bad_out);
    TEST_CHECK(rc == 1 && strstr(out, "mismatched topology") && !test_file_exists(bad_out), "topology: exit %d: %s", rc,
               out);
    rc = test_run(out, sizeof out, "%s/finesse-strain - %s/deformed.vtk -o %s", bin, dir, bad_out);
    TEST_CHECK(rc == 1 && strstr(out, "displacement") && !test_file_exists(bad_out), "no displacement: exit %d: %s", rc,
               out);
    rc = test_run(out, sizeof out, "%s/finesse-strain - %s/result.vtkhdf -o %s --truth %s/reference.vtkhdf", bin, dir,
                  bad_out, dir);
    TEST_CHECK(rc == 1 && strstr(out, "reference.vtkhdf") && !test_file_exists(bad_out), "truth without strain: %d: %s",
               rc, out);
    char empty[512], nan_path[512];
    write_bad_inputs(dir, empty, nan_path, sizeof empty);
    rc = test_run(out, sizeof out, "%s/finesse-strain - %s -o %s", bin, empty, bad_out);
    TEST_CHECK(rc == 1 && strstr(out, "empty.vtk") && !test_file_exists(bad_out), "empty: exit %d: %s", rc, out);
    rc = test_run(out, sizeof out, "%s/finesse-strain - %s -o %s", bin, nan_path, bad_out);
    TEST_CHECK(rc == 1 && strstr(out, "nan.vtk") && !test_file_exists(bad_out), "NaN: exit %d: %s", rc, out);
    rc = test_run(out, sizeof out, "%s/finesse-strain %s/result.vtkhdf -o %s", bin, dir, bad_out);
    TEST_CHECK(rc == 2, "one input: exit %d", rc);
    TEST_RUN_EXPECT(out, sizeof out, 0, "usage", "%s/finesse-strain -h", bin);
}

/* The summary's "areas" (what BLDM cannot see).  FE: the 9 x 9 mm grid of unit
 * quads stretched by 1.2 along x (u = 0.2 x), area 81 x 1.2 = 97.2 mm^2.
 * Target: the grid stretched by 2.4 along x (194.4 mm^2), so the FE covers its
 * columns x = 0, 2.4, ..., 9.6 (inside the FE's x <= 10.8: distance 0) and not
 * x = 12 and beyond (distance >= 1.2 mm).  With vertex weights the share of
 * the cells' area (half for the boundary columns), the covered share at 0.5 mm
 * is (0.5 + 4) / 9 = 1/2 exactly, at 2 mm (0.5 + 5) / 9. */
static void test_bldm_stage_areas(void)
{
    const char *dir = test_tmp_dir(), *bin = test_bin_dir();
    char fe_path[512], target_path[512], result[512], summary[512];
    snprintf(fe_path, sizeof fe_path, "%s/area-fe.vtkhdf", dir);
    snprintf(target_path, sizeof target_path, "%s/area-target.vtk", dir);
    snprintf(result, sizeof result, "%s/area-bldm.vtkhdf", dir);
    snprintf(summary, sizeof summary, "%s/area-bldm.json", dir);
    fin_mesh *fe = grid(10, 1, 0), *target = grid(10, 0, 0);
    fin_array *u;
    TEST_OK(fin_mesh_add_point_array(fe, "displacement", FIN_ARRAY_REAL, 3, &u));
    for (size_t i = 0; i < fe->n_points; i++)
        u->reals[3 * i] = 0.2 * fe->points[3 * i];
    for (size_t i = 0; i < target->n_points; i++)
        target->points[3 * i] *= 2.4;
    TEST_OK(fin_mesh_write(fe, fe_path, FIN_SPACE_LPS));
    TEST_OK(fin_mesh_write(target, target_path, FIN_SPACE_LPS));
    fin_mesh_destroy(&fe);
    fin_mesh_destroy(&target);
    int rc = test_run(out, sizeof out, "%s/finesse-bldm %s %s -o %s --json %s", bin, fe_path, target_path, result,
                      summary);
    TEST_CHECK(rc == 0, "finesse-bldm exit %d: %s", rc, out);
    TEST_CHECK(strstr(out, "only 50 %") != NULL, "no warning that half the target is not covered: %s", out);
    json_error_t error;
    json_t *j = json_load_file(summary, 0, &error);
    TEST_CHECK(j, "summary parses: %s", error.text);
    /* areas of flat grids: exact to round-off */
    TEST_CLOSE(number(j, "areas/fe"), 97.2, 0, 1e-12, "FE area 81 x 1.2");
    TEST_CLOSE(number(j, "areas/fe_reference"), 81.0, 0, 1e-12, "FE reference area");
    TEST_CLOSE(number(j, "areas/fe_stretch"), 1.2, 0, 1e-12, "FE area stretch");
    TEST_CLOSE(number(j, "areas/target"), 194.4, 0, 1e-12, "target area 81 x 2.4");
    TEST_CLOSE(number(j, "areas/fe_over_target"), 0.5, 0, 1e-12, "FE over target");
    TEST_CLOSE(number(j, "areas/target_over_fe_reference"), 2.4, 0, 1e-12, "target over FE reference");
    TEST_CLOSE(number(j, "areas/target_covered"), 0.5, 0, 1e-12, "covered share at 0.5 mm: (0.5 + 4) / 9");
    json_decref(j);
    rc = test_run(out, sizeof out, "%s/finesse-bldm %s %s -o %s --json %s -q --coverage-distance 2mm", bin, fe_path,
                  target_path, result, summary);
    TEST_CHECK(rc == 0, "finesse-bldm --coverage-distance 2mm exit %d: %s", rc, out);
    j = json_load_file(summary, 0, &error);
    TEST_CHECK(j, "summary parses: %s", error.text);
    TEST_CLOSE(number(j, "areas/target_covered"), 5.5 / 9.0, 0, 1e-12, "covered share at 2 mm: (0.5 + 5) / 9");
    TEST_CLOSE(number(j, "areas/coverage_distance"), 2.0, 0, 0, "coverage distance recorded");
    json_decref(j);
    /* a negative, a zero and a unitless distance: usage errors naming the option */
    static const char *bad[] = {"-1mm", "0 mm", "2"};
    for (int k = 0; k < 3; k++)
        TEST_RUN_EXPECT(out, sizeof out, 2, "--coverage-distance",
                        "%s/finesse-bldm %s %s -o %s --coverage-distance '%s'", bin, fe_path, target_path, result,
                        bad[k]);
}

TEST_MAIN(TEST(test_bldm_stage), TEST(test_bldm_stage_areas), TEST(test_bldm_stage_real_valve), TEST(test_strain_stage))
