/* test_convert.c: finesse-convert from the command line.
 *
 * Exit codes and messages for usage errors (2) and runtime failures (1), no
 * output left on failure, a VTKHDF -> VTKHDF conversion with --space RAS
 * checked through the library reader, metadata carried forward, and the real
 * reference surface (.vtk) converted to every output format and back.
 */
#include "fileio.h"
#include "log.h"
#include "mesh.h"
#include "surface_io.h"
#include "test.h"
#include "vtkhdf.h"

#include <math.h>
#include <string.h>

#define CONVERT "%s/finesse-convert"

/** 1 if the stage is built; otherwise marks the test skipped (the stage is not registered yet). */
static int have_convert(void)
{
    char path[1200];
    snprintf(path, sizeof path, "%s/finesse-convert", test_bin_dir());
    if (test_file_exists(path))
        return 1;
    test_skip("%s is not built", path);
    return 0;
}

static int build_mesh(fin_mesh **out)
{
    const double xyz[] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 2, 0, 0.5};
    const int64_t quad[] = {0, 1, 2, 3}, tri[] = {1, 4, 2};
    int status = FIN_OK;
    fin_mesh *mesh = NULL;
    fin_array *a;
    FIN_TRY(fin_mesh_create(&mesh));
    FIN_TRY(fin_mesh_set_points(mesh, 5, xyz));
    FIN_TRY(fin_mesh_add_cell(mesh, FIN_CELL_QUAD, 4, quad));
    FIN_TRY(fin_mesh_add_cell(mesh, FIN_CELL_TRIANGLE, 3, tri));
    FIN_TRY(fin_mesh_add_point_array(mesh, "displacement", FIN_ARRAY_REAL, 3, &a));
    for (size_t k = 0; k < 15; k++)
        a->reals[k] = 0.01 * (double)k;
    FIN_TRY(fin_mesh_add_cell_array(mesh, "leaflet", FIN_ARRAY_INT, 1, &a));
    a->ints[1] = 2;
    FIN_TRY(fin_mesh_set_metadata(mesh, "upstream", json_string("kept")));
    *out = mesh;
    return FIN_OK;
cleanup:
    fin_mesh_destroy(&mesh);
    return status;
}

static void test_convert_usage(void)
{
    if (!have_convert())
        return;
    const char *bin = test_bin_dir();
    char out[4096];
    const char *dir = test_tmp_dir();
    int rc = test_run(out, sizeof out, CONVERT " -h", bin);
    TEST_CHECK(rc == 0 && strstr(out, "usage: finesse-convert IN OUT"), "-h: rc %d: %s", rc, out);
    TEST_RUN_EXPECT(out, sizeof out, 0, "--space", CONVERT " --help", bin);
    TEST_RUN_EXPECT(out, sizeof out, 2, "expected IN and OUT", CONVERT, bin);
    TEST_RUN_EXPECT(out, sizeof out, 2, "finesse-convert: error: unknown option --frobnicate",
                    CONVERT " a.vtk b.vtkhdf --frobnicate", bin);
    rc = test_run(out, sizeof out, CONVERT " a.vtk b.vtkhdf --space XYZ --bogus", bin);
    TEST_CHECK(rc == 2 && strstr(out, "--space: expected LPS or RAS") && strstr(out, "--bogus"),
               "every bad option is reported: rc %d: %s", rc, out);
    TEST_RUN_EXPECT(out, sizeof out, 2, "--space", CONVERT " a.vtk b.vtkhdf --space", bin);
    TEST_RUN_EXPECT(out, sizeof out, 2, "a.obj: cannot read \".obj\"", CONVERT " a.obj b.vtkhdf", bin);
    TEST_RUN_EXPECT(out, sizeof out, 2, "b.ply: cannot write \".ply\"", CONVERT " a.vtk b.ply", bin);
    TEST_RUN_EXPECT(out, sizeof out, 2, "--binary applies to .vtk", CONVERT " a.vtk b.stl --binary", bin);
    TEST_RUN_EXPECT(out, sizeof out, 2, "unexpected argument c.vtk", CONVERT " a.vtk b.vtk c.vtk", bin);
    TEST_RUN_EXPECT(out, sizeof out, 1, "absent.vtk: cannot open",
                    CONVERT " %s/absent.vtk %s/out.vtkhdf", bin, dir, dir);
    char path[1200];
    snprintf(path, sizeof path, "%s/out.vtkhdf", dir);
    TEST_CHECK(!test_file_exists(path), "no output after a failure");
}

static void test_convert_malformed_input(void)
{
    if (!have_convert())
        return;
    const char *bin = test_bin_dir();
    const char *dir = test_tmp_dir();
    char in[1200], out_path[1200], out[4096];
    snprintf(in, sizeof in, "%s/bad.vtkhdf", dir);
    snprintf(out_path, sizeof out_path, "%s/out.vtkhdf", dir);
    FILE *f = fopen(in, "w");
    fputs("not hdf5\n", f);
    fclose(f);
    int rc = test_run(out, sizeof out, CONVERT " %s %s", bin, in, out_path);
    TEST_CHECK(rc == 1 && strstr(out, "bad.vtkhdf: not an HDF5 file"), "rc %d: %s", rc, out);
    TEST_CHECK(!test_file_exists(out_path), "no output for bad input");
    /* the output folder does not exist: runtime failure */
    fin_mesh *mesh = NULL;
    TEST_OK(build_mesh(&mesh));
    snprintf(in, sizeof in, "%s/good.vtkhdf", dir);
    TEST_OK(fin_vtkhdf_write(mesh, in, FIN_SPACE_LPS));
    fin_mesh_destroy(&mesh);
    TEST_RUN_EXPECT(out, sizeof out, 1, "cannot create output file", CONVERT " %s %s/none/out.vtkhdf", bin, in, dir);
}

static void test_convert_vtkhdf_ras(void)
{
    if (!have_convert())
        return;
    const char *bin = test_bin_dir();
    const char *dir = test_tmp_dir();
    char in[1200], ras[1200], back_path[1200], out[4096];
    snprintf(in, sizeof in, "%s/in.vtkhdf", dir);
    snprintf(ras, sizeof ras, "%s/ras.hdf", dir);
    snprintf(back_path, sizeof back_path, "%s/back.vtkhdf", dir);
    fin_mesh *mesh = NULL, *r = NULL, *back = NULL;
    TEST_OK(build_mesh(&mesh));
    TEST_OK(fin_vtkhdf_write(mesh, in, FIN_SPACE_LPS));
    int rc = test_run(out, sizeof out, CONVERT " -q %s %s --space RAS", bin, in, ras);
    TEST_CHECK(rc == 0 && out[0] == '\0', "-q conversion: rc %d, output \"%s\"", rc, out);
    TEST_RUN_EXPECT(out, sizeof out, 0, "5 points, 2 cells", CONVERT " %s %s", bin, ras, back_path);
    TEST_OK(fin_vtkhdf_read(ras, &r));
    TEST_CHECK(strcmp(json_string_value(json_object_get(r->metadata, "input_space")), "RAS") == 0,
               "the RAS file says RAS");
    TEST_OK(fin_vtkhdf_read(back_path, &back));
    TEST_CHECK(memcmp(back->points, mesh->points, 15 * sizeof(double)) == 0, "points survive LPS->RAS->LPS exactly");
    const fin_array *u = fin_mesh_point_array(back, "displacement");
    TEST_CHECK(u && memcmp(u->reals, fin_mesh_point_array(mesh, "displacement")->reals, 15 * sizeof(double)) == 0,
               "vector array survives exactly");
    TEST_CHECK(fin_mesh_cell_array(back, "leaflet")->ints[1] == 2, "cell array kept");
    TEST_CHECK(strcmp(json_string_value(json_object_get(back->metadata, "upstream")), "kept") == 0,
               "input metadata carried forward");
    json_t *record = json_object_get(back->metadata, "convert");
    TEST_CHECK(json_is_object(record) && json_integer_value(json_object_get(record, "points")) == 5 &&
               strcmp(json_string_value(json_object_get(record, "input_space")), "RAS") == 0 &&
               json_is_real(json_object_get(record, "read_wall_time_s")),
               "this run recorded under metadata \"convert\"");
    fin_mesh_destroy(&mesh);
    fin_mesh_destroy(&r);
    fin_mesh_destroy(&back);
}

/* The real reference surface through every output format and back. */
static void test_convert_reference_surface(void)
{
    if (!have_convert())
        return;
    const char *source = test_shared_data("texas-trivalve-1.1/healthy/reference.vtk");
    if (!source) {
        test_skip("../shared/data/texas-trivalve-1.1/healthy/reference.vtk is absent");
        return;
    }
    const char *bin = test_bin_dir();
    const char *dir = test_tmp_dir();
    char out[4096], h5[1200], vtk[1200], vtkb[1200], stl[1200], again[1200];
    snprintf(h5, sizeof h5, "%s/ref.vtkhdf", dir);
    snprintf(vtk, sizeof vtk, "%s/ref.vtk", dir);
    snprintf(vtkb, sizeof vtkb, "%s/ref-binary.vtk", dir);
    snprintf(stl, sizeof stl, "%s/ref.stl", dir);
    snprintf(again, sizeof again, "%s/again.vtkhdf", dir);
    int rc = test_run(out, sizeof out, CONVERT " %s %s", bin, source, h5);
    TEST_CHECK(rc == 0, "vtk -> vtkhdf: rc %d: %s", rc, out);
    fin_mesh *ref = NULL, *m = NULL;
    TEST_OK(fin_vtkhdf_read(h5, &ref));
    /* counts from the data set's README */
    TEST_CHECK(ref->n_points == 8587 && ref->n_cells == 8283, "%zu points, %zu cells", ref->n_points, ref->n_cells);
    TEST_CHECK(fin_mesh_cell_array(ref, "leaflet") && fin_mesh_point_array(ref, "annulus") &&
               fin_mesh_point_array(ref, "free_edge"), "arrays leaflet, annulus, free_edge kept");
    long annulus = 0;
    const fin_array *a = fin_mesh_point_array(ref, "annulus");
    for (size_t p = 0; p < a->tuples; p++)
        annulus += a->ints[p];
    TEST_CHECK(annulus == 244, "244 annulus nodes (README), got %ld", annulus);
    rc = test_run(out, sizeof out, CONVERT " %s %s && " CONVERT " %s %s --binary && " CONVERT " %s %s",
                  bin, h5, vtk, bin, h5, vtkb, bin, h5, stl);
    TEST_CHECK(rc == 0, "vtkhdf -> vtk, binary vtk, stl: rc %d: %s", rc, out);
    const char *copies[2] = {vtk, vtkb};
    for (int i = 0; i < 2; i++) {
        rc = test_run(out, sizeof out, CONVERT " %s %s", bin, copies[i], again);
        TEST_CHECK(rc == 0, "%s -> vtkhdf: rc %d: %s", copies[i], rc, out);
        TEST_OK(fin_vtkhdf_read(again, &m));
        TEST_CHECK(m->n_points == ref->n_points && m->n_cells == ref->n_cells, "%s: counts", copies[i]);
        for (size_t k = 0; k < 3 * m->n_points; k++)
            TEST_CLOSE(m->points[k], ref->points[k], 0, 1e-6, "legacy .vtk ASCII may print fewer digits");
        TEST_CHECK(memcmp(m->connectivity, ref->connectivity, (size_t)ref->offsets[ref->n_cells] * sizeof(int64_t)) == 0,
                   "%s: connectivity", copies[i]);
        const fin_array *leaflet = fin_mesh_cell_array(m, "leaflet");
        TEST_CHECK(leaflet && memcmp(leaflet->ints, fin_mesh_cell_array(ref, "leaflet")->ints,
                                     ref->n_cells * sizeof(int)) == 0, "%s: leaflet array", copies[i]);
        fin_mesh_destroy(&m);
    }
    rc = test_run(out, sizeof out, CONVERT " %s %s", bin, stl, again);
    TEST_CHECK(rc == 0, "stl -> vtkhdf: rc %d: %s", rc, out);
    TEST_OK(fin_vtkhdf_read(again, &m));
    /* STL stores triangles: each quad becomes two */
    size_t triangles = 0;
    for (size_t c = 0; c < ref->n_cells; c++)
        triangles += fin_mesh_cell_size(ref, c) - 2;
    TEST_CHECK(m->n_cells == triangles && m->n_points == ref->n_points, "stl: %zu cells (expected %zu), %zu points",
               m->n_cells, triangles, m->n_points);
    fin_mesh_destroy(&m);
    fin_mesh_destroy(&ref);
}

TEST_MAIN(TEST(test_convert_usage), TEST(test_convert_malformed_input), TEST(test_convert_vtkhdf_ras),
          TEST(test_convert_reference_surface))
