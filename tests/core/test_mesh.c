/* test_mesh.c: the mesh container, the allocation layer and atomic files. */
#include "fileio.h"
#include "log.h"
#include "mesh.h"
#include "test.h"

#include <string.h>

static int build_two_cells(fin_mesh **out)
{
    const double xyz[] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 2, 0, 0};
    const int64_t quad[] = {0, 1, 2, 3}, tri[] = {1, 4, 2};
    int status = FIN_OK;
    fin_mesh *mesh = NULL;
    FIN_TRY(fin_mesh_create(&mesh));
    FIN_TRY(fin_mesh_set_points(mesh, 5, xyz));
    FIN_TRY(fin_mesh_add_cell(mesh, FIN_CELL_QUAD, 4, quad));
    FIN_TRY(fin_mesh_add_cell(mesh, FIN_CELL_TRIANGLE, 3, tri));
    fin_array *a;
    FIN_TRY(fin_mesh_add_point_array(mesh, "displacement", FIN_ARRAY_REAL, 3, &a));
    a->reals[3 * 4 + 2] = 0.5;
    FIN_TRY(fin_mesh_add_cell_array(mesh, "leaflet", FIN_ARRAY_INT, 1, &a));
    a->ints[1] = 2;
    const int64_t ids[] = {0, 3};
    FIN_TRY(fin_mesh_add_node_set(mesh, "annulus", 2, ids));
    FIN_TRY(fin_mesh_set_metadata(mesh, "stage", json_string("test")));
    *out = mesh;
    return FIN_OK;
cleanup:
    fin_mesh_destroy(&mesh);
    return status;
}

static void test_mesh_build_copy_validate(void)
{
    fin_mesh *mesh = NULL, *copy = NULL;
    TEST_OK(build_two_cells(&mesh));
    TEST_OK(fin_mesh_validate(mesh, "memory"));
    TEST_OK(fin_mesh_copy(mesh, &copy));
    TEST_CHECK(copy->n_cells == 2 && copy->n_points == 5, "copy sizes");
    TEST_CHECK(fin_mesh_cell_size(copy, 1) == 3 && fin_mesh_cell_points(copy, 1)[1] == 4,
               "copied triangle");
    TEST_CHECK(fin_mesh_cell_array(copy, "leaflet")->ints[1] == 2, "copied cell array");
    TEST_CHECK(fin_mesh_node_set(copy, "annulus")->ids[1] == 3, "copied node set");
    TEST_CHECK(strcmp(json_string_value(json_object_get(copy->metadata, "stage")), "test") == 0,
               "copied metadata");
    double *x = NULL;
    TEST_OK(fin_mesh_current_points(copy, &x));
    TEST_CHECK(x[14] == 0.5, "current = reference + displacement");
    fin_free(x);
    int64_t *tri = NULL;
    size_t n_tri = 0;
    TEST_OK(fin_mesh_triangulate(copy, &tri, &n_tri, NULL));
    TEST_CHECK(n_tri == 3, "quad + triangle = 3 triangles, got %zu", n_tri);
    fin_free(tri);
    copy->connectivity[5] = 7; /* out of range */
    fin_log_capture(1);
    TEST_CHECK(fin_mesh_validate(copy, "memory") == FIN_ERR_INPUT, "index out of range detected");
    fin_log_capture(0);
    TEST_CHECK(strstr(fin_last_error(), "cell 1") != NULL, "message names the cell: %s",
               fin_last_error());
    fin_mesh_destroy(&mesh);
    fin_mesh_destroy(&copy);
    fin_mesh_destroy(&copy); /* destroy of NULL is a no-op */
}

/* Fail the n-th allocation for every n: every path must clean up (no leak). */
static void test_mesh_allocation_torture(void)
{
    long before = fin_alloc_live_blocks();
    fin_log_capture(1);
    for (long n = 0; n < 200; n++) {
        fin_mesh *mesh = NULL, *copy = NULL;
        fin_alloc_fail_after(n, 0);
        if (build_two_cells(&mesh) == FIN_OK)
            fin_mesh_copy(mesh, &copy);
        fin_alloc_fail_after(-1, 0);
        fin_mesh_destroy(&mesh);
        fin_mesh_destroy(&copy);
        TEST_CHECK(fin_alloc_live_blocks() == before, "leak after failing allocation %ld", n);
    }
    fin_log_capture(0);
}

static void test_atomic_file(void)
{
    char path[1200];
    snprintf(path, sizeof path, "%s/out.txt", test_tmp_dir());
    fin_atomic_file file;
    TEST_OK(fin_atomic_open(path, &file));
    fputs("partial", file.stream);
    TEST_CHECK(!test_file_exists(path), "final name must not exist before commit");
    fin_atomic_abort(&file);
    TEST_CHECK(!test_file_exists(path), "abort leaves nothing");
    TEST_OK(fin_atomic_open(path, &file));
    fputs("whole", file.stream);
    TEST_OK(fin_atomic_commit(&file));
    char *data = NULL;
    TEST_OK(fin_file_read_all(path, &data, NULL));
    TEST_CHECK(strcmp(data, "whole") == 0, "content after commit: %s", data);
    fin_free(data);
    TEST_CHECK(strcmp(fin_path_extension("a/b/curve.MRK.json"), ".mrk.json") == 0, "extension");
    TEST_CHECK(strcmp(fin_path_extension("x.vtkhdf"), ".vtkhdf") == 0, "extension");
}

TEST_MAIN(TEST(test_mesh_build_copy_validate), TEST(test_mesh_allocation_torture),
          TEST(test_atomic_file))
