/* test_vtkhdf.c: VTKHDF write/read round trip, the malformed-file set, atomic writes.
 *
 * The malformed files are made by writing a good file with fin_vtkhdf_write
 * and then breaking one thing in it with the HDF5 API (a dataset deleted,
 * replaced by one of the wrong shape or with wrong values, an attribute
 * changed).  Each must give the expected status and a message that names the
 * file and the dataset, and must not crash or leak.
 */
#include "fileio.h"
#include "log.h"
#include "mesh.h"
#include "surface_io.h"
#include "test.h"
#include "vtkhdf.h"

#include <hdf5.h>
#include <math.h>
#include <string.h>

/* Five points, one quad and two triangles, arrays of both types with 1 and 3
 * components on points and cells, two sets and nested metadata. */
static int build_mesh(fin_mesh **out)
{
    const double xyz[] = {0.125, -3.5, 7.0, 1.0e-3, 2.0, -1.0, 1.5, 1.25, 0.0,
                          -0.75, 1.0, 3.3, 2.0, 0.1, 1e5, 4.0, 4.0, 4.0};
    const int64_t quad[] = {0, 1, 2, 3}, tri[] = {1, 4, 2}, tri2[] = {4, 5, 2};
    int status = FIN_OK;
    fin_mesh *mesh = NULL;
    fin_array *a;
    FIN_TRY(fin_mesh_create(&mesh));
    FIN_TRY(fin_mesh_set_points(mesh, 6, xyz));
    FIN_TRY(fin_mesh_add_cell(mesh, FIN_CELL_QUAD, 4, quad));
    FIN_TRY(fin_mesh_add_cell(mesh, FIN_CELL_TRIANGLE, 3, tri));
    FIN_TRY(fin_mesh_add_cell(mesh, FIN_CELL_TRIANGLE, 3, tri2));
    FIN_TRY(fin_mesh_add_point_array(mesh, "displacement", FIN_ARRAY_REAL, 3, &a));
    for (size_t k = 0; k < 18; k++)
        a->reals[k] = 0.1 * (double)k - 0.7;
    FIN_TRY(fin_mesh_add_point_array(mesh, "annulus", FIN_ARRAY_INT, 1, &a));
    a->ints[0] = 1;
    a->ints[3] = 1;
    FIN_TRY(fin_mesh_add_point_array(mesh, "weight", FIN_ARRAY_REAL, 1, &a));
    for (size_t k = 0; k < 6; k++)
        a->reals[k] = 1.0 / (double)(k + 3);
    FIN_TRY(fin_mesh_add_point_array(mesh, "triple", FIN_ARRAY_INT, 3, &a));
    for (size_t k = 0; k < 18; k++)
        a->ints[k] = (int)k * 1000003 - 2000000000;
    FIN_TRY(fin_mesh_add_cell_array(mesh, "leaflet", FIN_ARRAY_INT, 1, &a));
    a->ints[0] = 1;
    a->ints[1] = 2;
    a->ints[2] = 3;
    FIN_TRY(fin_mesh_add_cell_array(mesh, "normal", FIN_ARRAY_REAL, 3, &a));
    for (size_t k = 0; k < 9; k++)
        a->reals[k] = (double)k / 7.0;
    FIN_TRY(fin_mesh_add_cell_array(mesh, "strain", FIN_ARRAY_REAL, 1, &a));
    a->reals[1] = 0.25;
    a->reals[2] = -1e-300;
    const int64_t annulus[] = {0, 3, 5}, cells[] = {2};
    FIN_TRY(fin_mesh_add_node_set(mesh, "annulus", 3, annulus));
    FIN_TRY(fin_mesh_add_cell_set(mesh, "belly", 1, cells));
    json_t *settings = json_pack("{s:f, s:s, s:[i,i], s:b}", "pressure_MPa", 0.0133, "label",
                                 "uni\xc3\xa7ode \"quoted\"", "steps", 3, 7, "ok", 1);
    FIN_TRY(fin_mesh_set_metadata(mesh, "settings", settings));
    FIN_TRY(fin_mesh_set_metadata(mesh, "stage", json_string("test")));
    *out = mesh;
    return FIN_OK;
cleanup:
    fin_mesh_destroy(&mesh);
    return status;
}

/** Compare two array lists exactly (doubles are stored as doubles). */
static int same_arrays(const fin_array_list *a, const fin_array_list *b, int flip_vectors, char *why,
                       size_t why_size)
{
    if (a->count != b->count) {
        snprintf(why, why_size, "%zu arrays, expected %zu", b->count, a->count);
        return 0;
    }
    for (size_t i = 0; i < a->count; i++) {
        const fin_array *x = a->items[i], *y = b->items[i];
        if (strcmp(x->name, y->name) != 0 || x->type != y->type || x->components != y->components ||
            x->tuples != y->tuples) {
            snprintf(why, why_size, "array %zu: %s/%d/%d/%zu, expected %s/%d/%d/%zu", i, y->name,
                     (int)y->type, y->components, y->tuples, x->name, (int)x->type, x->components,
                     x->tuples);
            return 0;
        }
        size_t n = x->tuples * (size_t)x->components;
        for (size_t k = 0; k < n; k++) {
            int vector = flip_vectors && x->type == FIN_ARRAY_REAL && x->components == 3 && k % 3 < 2;
            if (x->type == FIN_ARRAY_INT ? x->ints[k] != y->ints[k]
                                         : x->reals[k] != (vector ? -y->reals[k] : y->reals[k])) {
                snprintf(why, why_size, "array %s: value %zu differs", x->name, k);
                return 0;
            }
        }
    }
    return 1;
}

static void test_vtkhdf_round_trip(void)
{
    fin_mesh *mesh = NULL, *back = NULL;
    char path[1200], why[256];
    snprintf(path, sizeof path, "%s/mesh.vtkhdf", test_tmp_dir());
    TEST_OK(build_mesh(&mesh));
    TEST_OK(fin_vtkhdf_write(mesh, path, FIN_SPACE_LPS));
    TEST_OK(fin_vtkhdf_read(path, &back));
    TEST_CHECK(back->n_points == 6 && back->n_cells == 3, "sizes %zu %zu", back->n_points, back->n_cells);
    /* exact: 64-bit doubles written and read without conversion */
    TEST_CHECK(memcmp(back->points, mesh->points, 18 * sizeof(double)) == 0, "points differ");
    for (size_t c = 0; c <= 3; c++)
        TEST_CHECK(back->offsets[c] == mesh->offsets[c], "offset %zu", c);
    TEST_CHECK(memcmp(back->connectivity, mesh->connectivity, 10 * sizeof(int64_t)) == 0, "connectivity");
    TEST_CHECK(memcmp(back->cell_types, mesh->cell_types, 3) == 0, "cell types");
    TEST_CHECK(same_arrays(&mesh->point_data, &back->point_data, 0, why, sizeof why), "point data: %s", why);
    TEST_CHECK(same_arrays(&mesh->cell_data, &back->cell_data, 0, why, sizeof why), "cell data: %s", why);
    const fin_set *s = fin_mesh_node_set(back, "annulus");
    TEST_CHECK(s && s->count == 3 && s->ids[2] == 5, "node set annulus");
    s = fin_mesh_cell_set(back, "belly");
    TEST_CHECK(s && s->count == 1 && s->ids[0] == 2, "cell set belly");
    TEST_CHECK(back->node_sets.count == 1 && back->cell_sets.count == 1, "set counts");
    json_t *expected = json_deep_copy(mesh->metadata);
    json_object_set_new(expected, "input_space", json_string("LPS"));
    TEST_CHECK(json_equal(expected, back->metadata), "metadata differs");
    json_decref(expected);
    /* an empty mesh round-trips too */
    fin_mesh *empty = NULL;
    TEST_OK(fin_mesh_create(&empty));
    TEST_OK(fin_vtkhdf_write(empty, path, FIN_SPACE_LPS));
    fin_mesh_destroy(&empty);
    TEST_OK(fin_vtkhdf_read(path, &empty));
    TEST_CHECK(empty->n_points == 0 && empty->n_cells == 0, "empty mesh");
    fin_mesh_destroy(&empty);
    fin_mesh_destroy(&mesh);
    fin_mesh_destroy(&back);
}

/** Read the raw Points dataset of a file (6 points) with the HDF5 API. */
static int read_raw_points(const char *path, double *xyz)
{
    hid_t file = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
    hid_t dataset = H5Dopen2(file, "/VTKHDF/Points", H5P_DEFAULT);
    herr_t ok = H5Dread(dataset, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, xyz);
    H5Dclose(dataset);
    H5Fclose(file);
    return ok >= 0;
}

static void test_vtkhdf_ras(void)
{
    fin_mesh *mesh = NULL, *back = NULL;
    char path[1200], why[256];
    snprintf(path, sizeof path, "%s/ras.vtkhdf", test_tmp_dir());
    TEST_OK(build_mesh(&mesh));
    TEST_OK(fin_vtkhdf_write(mesh, path, FIN_SPACE_RAS));
    double raw[18];
    TEST_CHECK(read_raw_points(path, raw), "raw points readable");
    for (size_t k = 0; k < 18; k++)
        TEST_CHECK(raw[k] == (k % 3 < 2 ? -mesh->points[k] : mesh->points[k]),
                   "RAS file: coordinate %zu is %g (x, y must be negated)", k, raw[k]);
    TEST_OK(fin_vtkhdf_read(path, &back));
    /* negation is exact, so reading RAS back gives the LPS points bit for bit */
    TEST_CHECK(memcmp(back->points, mesh->points, 18 * sizeof(double)) == 0, "points back in LPS");
    TEST_CHECK(same_arrays(&mesh->point_data, &back->point_data, 0, why, sizeof why), "point data: %s", why);
    TEST_CHECK(same_arrays(&mesh->cell_data, &back->cell_data, 0, why, sizeof why), "cell data: %s", why);
    TEST_CHECK(strcmp(json_string_value(json_object_get(back->metadata, "input_space")), "RAS") == 0,
               "input_space recorded");
    fin_mesh_destroy(&mesh);
    fin_mesh_destroy(&back);
}

/* --- the malformed set -------------------------------------------------- */

static void delete_link(hid_t file, const char *name) { H5Ldelete(file, name, H5P_DEFAULT); }

static void put_int64(hid_t file, const char *name, int rank, const hsize_t *dims, const int64_t *values)
{
    delete_link(file, name);
    hid_t space = H5Screate_simple(rank, dims, NULL);
    hid_t dataset = H5Dcreate2(file, name, H5T_STD_I64LE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    if (values)
        H5Dwrite(dataset, H5T_NATIVE_INT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, values);
    H5Dclose(dataset);
    H5Sclose(space);
}

static void put_double(hid_t file, const char *name, int rank, const hsize_t *dims, const double *values)
{
    delete_link(file, name);
    hid_t space = H5Screate_simple(rank, dims, NULL);
    hid_t dataset = H5Dcreate2(file, name, H5T_IEEE_F64LE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    if (values)
        H5Dwrite(dataset, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values);
    H5Dclose(dataset);
    H5Sclose(space);
}

static void put_bytes(hid_t file, const char *name, const char *text)
{
    delete_link(file, name);
    hsize_t dims[1] = {strlen(text)};
    hid_t space = H5Screate_simple(1, dims, NULL);
    hid_t dataset = H5Dcreate2(file, name, H5T_STD_U8LE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    H5Dwrite(dataset, H5T_NATIVE_UCHAR, H5S_ALL, H5S_ALL, H5P_DEFAULT, text);
    H5Dclose(dataset);
    H5Sclose(space);
}

static void put_string_attribute(hid_t file, const char *name, const char *text)
{
    hid_t root = H5Gopen2(file, "/VTKHDF", H5P_DEFAULT);
    H5Adelete(root, name);
    hid_t type = H5Tcopy(H5T_C_S1);
    H5Tset_size(type, strlen(text));
    hid_t space = H5Screate(H5S_SCALAR);
    hid_t attribute = H5Acreate2(root, name, type, space, H5P_DEFAULT, H5P_DEFAULT);
    H5Awrite(attribute, type, text);
    H5Aclose(attribute);
    H5Sclose(space);
    H5Tclose(type);
    H5Gclose(root);
}

static void put_version(hid_t file, int64_t major)
{
    hid_t root = H5Gopen2(file, "/VTKHDF", H5P_DEFAULT);
    hid_t attribute = H5Aopen(root, "Version", H5P_DEFAULT);
    int64_t version[2] = {major, 0};
    H5Awrite(attribute, H5T_NATIVE_INT64, version);
    H5Aclose(attribute);
    H5Gclose(root);
}

enum breakage {
    B_NO_ROOT, B_TYPE, B_VERSION, B_NO_POINTS, B_NO_OFFSETS, B_NO_CONNECTIVITY, B_NO_TYPES,
    B_POINTS_SHAPE, B_POINTS_RANK3, B_NPOINTS_BIG, B_TWO_PIECES, B_NEGATIVE_COUNT, B_OFFSETS_DECREASE,
    B_OFFSETS_START, B_OFFSETS_END, B_CONNECTIVITY_RANGE, B_CONNECTIVITY_NEGATIVE, B_NCONN_WRONG,
    B_POINT_NAN, B_POINT_INF, B_HUGE_POINTS, B_HUGE_CONNECTIVITY, B_CELL_TYPE, B_POINT_DATA_TUPLES,
    B_CELL_DATA_NAN, B_METADATA_JSON, B_METADATA_ARRAY, B_NODESET_RANGE, B_POINTS_STRING,
    B_REPEATED_ID, B_COUNT
};

struct malformed_case {
    enum breakage what;
    int status;          /* expected status */
    const char *needle;  /* the dataset or attribute the message must name */
};

static const struct malformed_case malformed_cases[] = {
    {B_NO_ROOT, FIN_ERR_FORMAT, "/VTKHDF"},
    {B_TYPE, FIN_ERR_FORMAT, "ImageData"},
    {B_VERSION, FIN_ERR_FORMAT, "version 3.0"},
    {B_NO_POINTS, FIN_ERR_FORMAT, "/VTKHDF/Points"},
    {B_NO_OFFSETS, FIN_ERR_FORMAT, "/VTKHDF/Offsets"},
    {B_NO_CONNECTIVITY, FIN_ERR_FORMAT, "/VTKHDF/Connectivity"},
    {B_NO_TYPES, FIN_ERR_FORMAT, "/VTKHDF/Types"},
    {B_POINTS_SHAPE, FIN_ERR_FORMAT, "/VTKHDF/Points"},
    {B_POINTS_RANK3, FIN_ERR_FORMAT, "/VTKHDF/Points"},
    {B_NPOINTS_BIG, FIN_ERR_FORMAT, "/VTKHDF/Points"},
    {B_TWO_PIECES, FIN_ERR_FORMAT, "/VTKHDF/NumberOfPoints"},
    {B_NEGATIVE_COUNT, FIN_ERR_FORMAT, "/VTKHDF/NumberOfCells"},
    {B_OFFSETS_DECREASE, FIN_ERR_FORMAT, "/VTKHDF/Offsets"},
    {B_OFFSETS_START, FIN_ERR_FORMAT, "/VTKHDF/Offsets"},
    {B_OFFSETS_END, FIN_ERR_FORMAT, "/VTKHDF/Offsets"},
    {B_CONNECTIVITY_RANGE, FIN_ERR_FORMAT, "/VTKHDF/Connectivity"},
    {B_CONNECTIVITY_NEGATIVE, FIN_ERR_FORMAT, "/VTKHDF/Connectivity"},
    {B_NCONN_WRONG, FIN_ERR_FORMAT, "/VTKHDF/Connectivity"},
    {B_POINT_NAN, FIN_ERR_INPUT, "/VTKHDF/Points"},
    {B_POINT_INF, FIN_ERR_INPUT, "point 4"},
    {B_HUGE_POINTS, FIN_ERR_FORMAT, "/VTKHDF/Points"},
    {B_HUGE_CONNECTIVITY, FIN_ERR_FORMAT, "/VTKHDF/Offsets"},
    {B_CELL_TYPE, FIN_ERR_FORMAT, "/VTKHDF/Types"},
    {B_POINT_DATA_TUPLES, FIN_ERR_FORMAT, "/VTKHDF/PointData/weight"},
    {B_CELL_DATA_NAN, FIN_ERR_INPUT, "/VTKHDF/CellData/strain"},
    {B_METADATA_JSON, FIN_ERR_FORMAT, "/VTKHDF/FieldData/finesse_metadata"},
    {B_METADATA_ARRAY, FIN_ERR_FORMAT, "/VTKHDF/FieldData/finesse_metadata"},
    {B_NODESET_RANGE, FIN_ERR_FORMAT, "/VTKHDF/FieldData/nodeset_annulus"},
    {B_POINTS_STRING, FIN_ERR_FORMAT, "/VTKHDF/Points"},
    {B_REPEATED_ID, FIN_ERR_INPUT, "cell 0"},
};

/** Break @p what in the (good) file at @p path. */
static void break_file(const char *path, enum breakage what)
{
    hid_t file = H5Fopen(path, H5F_ACC_RDWR, H5P_DEFAULT);
    hsize_t one[1] = {1};
    const hsize_t points_dims[2] = {6, 3};
    double xyz[18] = {0};
    for (size_t k = 0; k < 18; k++)
        xyz[k] = (double)k;
    switch (what) {
    case B_NO_ROOT:
        H5Lmove(file, "/VTKHDF", file, "/Other", H5P_DEFAULT, H5P_DEFAULT);
        break;
    case B_TYPE:
        put_string_attribute(file, "Type", "ImageData");
        break;
    case B_VERSION:
        put_version(file, 3);
        break;
    case B_NO_POINTS:
        delete_link(file, "/VTKHDF/Points");
        break;
    case B_NO_OFFSETS:
        delete_link(file, "/VTKHDF/Offsets");
        break;
    case B_NO_CONNECTIVITY:
        delete_link(file, "/VTKHDF/Connectivity");
        break;
    case B_NO_TYPES:
        delete_link(file, "/VTKHDF/Types");
        break;
    case B_POINTS_SHAPE: {
        hsize_t dims[2] = {9, 2};
        put_double(file, "/VTKHDF/Points", 2, dims, xyz);
        break;
    }
    case B_POINTS_RANK3: {
        hsize_t dims[3] = {6, 3, 1};
        delete_link(file, "/VTKHDF/Points");
        hid_t space = H5Screate_simple(3, dims, NULL);
        hid_t d = H5Dcreate2(file, "/VTKHDF/Points", H5T_IEEE_F64LE, space, H5P_DEFAULT, H5P_DEFAULT,
                             H5P_DEFAULT);
        H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, xyz);
        H5Dclose(d);
        H5Sclose(space);
        break;
    }
    case B_NPOINTS_BIG: {
        const int64_t n = 7;
        put_int64(file, "/VTKHDF/NumberOfPoints", 1, one, &n);
        break;
    }
    case B_TWO_PIECES: {
        hsize_t two[1] = {2};
        const int64_t n[2] = {3, 3};
        put_int64(file, "/VTKHDF/NumberOfPoints", 1, two, n);
        break;
    }
    case B_NEGATIVE_COUNT: {
        const int64_t n = -3;
        put_int64(file, "/VTKHDF/NumberOfCells", 1, one, &n);
        break;
    }
    case B_OFFSETS_DECREASE: {
        hsize_t dims[1] = {4};
        const int64_t offsets[4] = {0, 4, 3, 10};
        put_int64(file, "/VTKHDF/Offsets", 1, dims, offsets);
        break;
    }
    case B_OFFSETS_START: {
        hsize_t dims[1] = {4};
        const int64_t offsets[4] = {1, 4, 7, 10};
        put_int64(file, "/VTKHDF/Offsets", 1, dims, offsets);
        break;
    }
    case B_OFFSETS_END: {
        hsize_t dims[1] = {4};
        const int64_t offsets[4] = {0, 4, 7, 9};
        put_int64(file, "/VTKHDF/Offsets", 1, dims, offsets);
        break;
    }
    case B_CONNECTIVITY_RANGE:
    case B_CONNECTIVITY_NEGATIVE: {
        hsize_t dims[1] = {10};
        int64_t ids[10] = {0, 1, 2, 3, 1, 4, 2, 4, 5, 2};
        ids[8] = what == B_CONNECTIVITY_RANGE ? 6 : -1;
        put_int64(file, "/VTKHDF/Connectivity", 1, dims, ids);
        break;
    }
    case B_NCONN_WRONG: {
        const int64_t n = 11;
        put_int64(file, "/VTKHDF/NumberOfConnectivityIds", 1, one, &n);
        break;
    }
    case B_POINT_NAN:
    case B_POINT_INF:
        xyz[13] = what == B_POINT_NAN ? NAN : -INFINITY;
        put_double(file, "/VTKHDF/Points", 2, points_dims, xyz);
        break;
    case B_HUGE_POINTS: {
        /* declared 10^12 points, a dataset of that shape that stores nothing */
        const int64_t n = 1000000000000LL;
        put_int64(file, "/VTKHDF/NumberOfPoints", 1, one, &n);
        hsize_t dims[2] = {(hsize_t)n, 3};
        put_double(file, "/VTKHDF/Points", 2, dims, NULL);
        break;
    }
    case B_HUGE_CONNECTIVITY: {
        const int64_t n = 4000000000000LL;
        put_int64(file, "/VTKHDF/NumberOfCells", 1, one, &n);
        hsize_t dims[1] = {(hsize_t)n + 1};
        put_int64(file, "/VTKHDF/Offsets", 1, dims, NULL);
        break;
    }
    case B_CELL_TYPE: {
        hid_t d = H5Dopen2(file, "/VTKHDF/Types", H5P_DEFAULT);
        const unsigned char types[3] = {10, 5, 5}; /* a tetrahedron of 4 points */
        H5Dwrite(d, H5T_NATIVE_UCHAR, H5S_ALL, H5S_ALL, H5P_DEFAULT, types);
        H5Dclose(d);
        break;
    }
    case B_POINT_DATA_TUPLES: {
        hsize_t dims[1] = {5};
        put_double(file, "/VTKHDF/PointData/weight", 1, dims, xyz);
        break;
    }
    case B_CELL_DATA_NAN: {
        hsize_t dims[1] = {3};
        const double values[3] = {0, NAN, 1};
        put_double(file, "/VTKHDF/CellData/strain", 1, dims, values);
        break;
    }
    case B_METADATA_JSON:
        put_bytes(file, "/VTKHDF/FieldData/finesse_metadata", "{\"a\": 1,");
        break;
    case B_METADATA_ARRAY:
        put_bytes(file, "/VTKHDF/FieldData/finesse_metadata", "[1, 2]");
        break;
    case B_NODESET_RANGE: {
        hsize_t dims[1] = {2};
        const int64_t ids[2] = {0, 6};
        put_int64(file, "/VTKHDF/FieldData/nodeset_annulus", 1, dims, ids);
        break;
    }
    case B_POINTS_STRING: {
        delete_link(file, "/VTKHDF/Points");
        hid_t type = H5Tcopy(H5T_C_S1);
        H5Tset_size(type, 8);
        hsize_t dims[2] = {6, 3};
        hid_t space = H5Screate_simple(2, dims, NULL);
        hid_t d = H5Dcreate2(file, "/VTKHDF/Points", type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
        H5Dclose(d);
        H5Sclose(space);
        H5Tclose(type);
        break;
    }
    case B_REPEATED_ID: {
        hsize_t dims[1] = {10};
        const int64_t ids[10] = {0, 1, 1, 3, 1, 4, 2, 4, 5, 2};
        put_int64(file, "/VTKHDF/Connectivity", 1, dims, ids);
        break;
    }
    case B_COUNT:
        break;
    }
    H5Fclose(file);
}

static void test_vtkhdf_malformed(void)
{
    fin_mesh *mesh = NULL;
    char path[1200];
    const char *dir = test_tmp_dir();
    TEST_OK(build_mesh(&mesh));
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
    long before = fin_alloc_live_blocks();
    fin_log_capture(1);
    for (size_t i = 0; i < sizeof malformed_cases / sizeof malformed_cases[0]; i++) {
        const struct malformed_case *c = &malformed_cases[i];
        snprintf(path, sizeof path, "%s/bad-%d.vtkhdf", dir, (int)c->what);
        TEST_OK(fin_vtkhdf_write(mesh, path, FIN_SPACE_LPS));
        break_file(path, c->what);
        fin_mesh *back = NULL;
        fin_clear_error();
        int status = fin_vtkhdf_read(path, &back);
        TEST_CHECK(status == c->status && back == NULL, "case %d: status %d (expected %d): %s",
                   (int)c->what, status, c->status, fin_last_error());
        TEST_CHECK(strstr(fin_last_error(), path) != NULL, "case %d: message names the file: %s",
                   (int)c->what, fin_last_error());
        TEST_CHECK(strstr(fin_last_error(), c->needle) != NULL, "case %d: message names \"%s\": %s",
                   (int)c->what, c->needle, fin_last_error());
        TEST_CHECK(fin_alloc_live_blocks() == before, "case %d: leak", (int)c->what);
        /* every HDF5 object the reader opened is closed again (no file left open) */
        TEST_CHECK(H5Fget_obj_count(H5F_OBJ_ALL, H5F_OBJ_ALL) == 0, "case %d: %ld HDF5 objects left open",
                   (int)c->what, (long)H5Fget_obj_count(H5F_OBJ_ALL, H5F_OBJ_ALL));
    }
    /* not HDF5 at all; missing file */
    snprintf(path, sizeof path, "%s/text.vtkhdf", dir);
    FILE *f = fopen(path, "w");
    fputs("# vtk DataFile Version 4.2\n", f);
    fclose(f);
    fin_mesh *back = NULL;
    TEST_CHECK(fin_vtkhdf_read(path, &back) == FIN_ERR_FORMAT, "text file");
    TEST_CHECK(strstr(fin_last_error(), "not an HDF5 file"), "%s", fin_last_error());
    snprintf(path, sizeof path, "%s/absent.vtkhdf", dir);
    TEST_CHECK(fin_vtkhdf_read(path, &back) == FIN_ERR_IO, "missing file");
    TEST_CHECK(strstr(fin_last_error(), path), "%s", fin_last_error());
    fin_log_capture(0);
    fin_mesh_destroy(&mesh);
}

static void test_vtkhdf_atomic(void)
{
    fin_mesh *mesh = NULL;
    char dir[1100], path[1200];
    snprintf(dir, sizeof dir, "%s", test_tmp_dir());
    TEST_OK(build_mesh(&mesh));
    fin_log_capture(1);
    snprintf(path, sizeof path, "%s/no/such/dir/out.vtkhdf", dir);
    TEST_CHECK(fin_vtkhdf_write(mesh, path, FIN_SPACE_LPS) == FIN_ERR_IO, "non-existent folder");
    TEST_CHECK(strstr(fin_last_error(), path), "message names the file: %s", fin_last_error());
    TEST_CHECK(test_count_entries(dir) == 0, "nothing left behind");
    /* a NaN is refused before anything is created */
    snprintf(path, sizeof path, "%s/nan.vtkhdf", dir);
    mesh->points[4] = NAN;
    TEST_CHECK(fin_vtkhdf_write(mesh, path, FIN_SPACE_LPS) == FIN_ERR_INPUT, "NaN point refused");
    TEST_CHECK(strstr(fin_last_error(), "point 1"), "names the point: %s", fin_last_error());
    TEST_CHECK(test_count_entries(dir) == 0, "nothing written for a NaN mesh");
    mesh->points[4] = 2.0;
    fin_mesh_point_array(mesh, "weight")->reals[2] = INFINITY;
    TEST_CHECK(fin_vtkhdf_write(mesh, path, FIN_SPACE_LPS) == FIN_ERR_INPUT, "Inf value refused");
    TEST_CHECK(test_count_entries(dir) == 0, "nothing written for an Inf array");
    fin_mesh_point_array(mesh, "weight")->reals[2] = 0.2;
    /* a failure in the middle of writing (a name HDF5 cannot hold) removes the
     * temporary and leaves an existing file as it was */
    snprintf(path, sizeof path, "%s/keep.vtkhdf", dir);
    TEST_OK(fin_vtkhdf_write(mesh, path, FIN_SPACE_LPS));
    fin_array *bad = NULL;
    TEST_OK(fin_mesh_add_cell_array(mesh, "a/b", FIN_ARRAY_INT, 1, &bad));
    TEST_CHECK(fin_vtkhdf_write(mesh, path, FIN_SPACE_LPS) == FIN_ERR_INPUT, "slash in a name");
    TEST_CHECK(strstr(fin_last_error(), "a/b"), "names the array: %s", fin_last_error());
    TEST_CHECK(test_count_entries(dir) == 1, "only the old file remains, no temporary");
    fin_mesh *back = NULL;
    TEST_OK(fin_vtkhdf_read(path, &back));
    TEST_CHECK(back->cell_data.count == 3, "old file intact");
    fin_mesh_destroy(&back);
    fin_log_capture(0);
    fin_mesh_destroy(&mesh);
}

/* Fail the n-th allocation for every n, writing and reading: no leak, no crash. */
static void test_vtkhdf_allocation_torture(void)
{
    fin_mesh *mesh = NULL;
    char path[1200], path2[1200];
    const char *dir = test_tmp_dir();
    snprintf(path, sizeof path, "%s/good.vtkhdf", dir);
    snprintf(path2, sizeof path2, "%s/torture.vtkhdf", dir);
    TEST_OK(build_mesh(&mesh));
    TEST_OK(fin_vtkhdf_write(mesh, path, FIN_SPACE_RAS));
    long before = fin_alloc_live_blocks();
    fin_log_capture(1);
    int read_ok = 0, write_ok = 0;
    for (long n = 0; n < 400 && !(read_ok && write_ok); n++) {
        fin_mesh *back = NULL;
        fin_alloc_fail_after(n, 0);
        int status = fin_vtkhdf_read(path, &back);
        fin_alloc_fail_after(-1, 0);
        TEST_CHECK((status == FIN_OK) == (back != NULL), "status and result agree at %ld", n);
        TEST_CHECK(status == FIN_OK || status == FIN_ERR_MEMORY, "allocation %ld: status %d: %s", n,
                   status, fin_last_error());
        read_ok |= status == FIN_OK;
        fin_mesh_destroy(&back);
        fin_alloc_fail_after(n, 0);
        status = fin_vtkhdf_write(mesh, path2, FIN_SPACE_RAS);
        fin_alloc_fail_after(-1, 0);
        TEST_CHECK(status == FIN_OK || status == FIN_ERR_MEMORY, "write: allocation %ld: status %d: %s",
                   n, status, fin_last_error());
        TEST_CHECK(status == FIN_OK || !test_file_exists(path2), "failed write left a file");
        write_ok |= status == FIN_OK;
        remove(path2);
        TEST_CHECK(fin_alloc_live_blocks() == before, "leak after failing allocation %ld", n);
        TEST_CHECK(H5Fget_obj_count(H5F_OBJ_ALL, H5F_OBJ_ALL) == 0, "HDF5 objects left open at %ld", n);
    }
    TEST_CHECK(read_ok && write_ok, "the torture loop reached a successful read and write");
    TEST_CHECK(test_count_entries(dir) == 1, "no temporaries left behind");
    fin_log_capture(0);
    fin_mesh_destroy(&mesh);
}

/* fin_mesh_read / fin_mesh_write choose the format by extension. */
static void test_surface_io_dispatch(void)
{
    fin_mesh *mesh = NULL, *back = NULL;
    char path[1200];
    const char *dir = test_tmp_dir();
    TEST_OK(build_mesh(&mesh));
    const char *extensions[] = {".hdf", ".VTKHDF", ".vtk", ".stl"};
    for (size_t i = 0; i < 4; i++) {
        snprintf(path, sizeof path, "%s/mesh%s", dir, extensions[i]);
        TEST_OK(fin_mesh_write(mesh, path, FIN_SPACE_LPS));
        TEST_OK(fin_mesh_read(path, &back));
        /* STL holds triangles only: the quad comes back as two */
        size_t cells = i == 3 ? 4 : 3;
        TEST_CHECK(back->n_points == 6 && back->n_cells == cells, "%s: %zu points, %zu cells", extensions[i],
                   back->n_points, back->n_cells);
        for (size_t k = 0; k < 18; k++)
            TEST_CLOSE(back->points[k], mesh->points[k], 0, i == 3 ? 1e-7 : 1e-15,
                       "STL stores float32 (6e-8 relative); the others keep doubles");
        fin_mesh_destroy(&back);
    }
    fin_log_capture(1);
    snprintf(path, sizeof path, "%s/mesh.obj", dir);
    TEST_CHECK(fin_mesh_read(path, &back) == FIN_ERR_USAGE && back == NULL, "unknown extension on reading");
    TEST_CHECK(strstr(fin_last_error(), path) && strstr(fin_last_error(), ".vtkhdf, .hdf, .vtk, .vtp, .stl, .ply"),
               "message lists the readable formats: %s", fin_last_error());
    TEST_CHECK(fin_mesh_write(mesh, path, FIN_SPACE_LPS) == FIN_ERR_USAGE, "unknown extension on writing");
    TEST_CHECK(strstr(fin_last_error(), ".vtkhdf, .hdf, .vtk, .stl"), "lists the writable formats: %s",
               fin_last_error());
    snprintf(path, sizeof path, "%s/mesh.ply", dir);
    TEST_CHECK(fin_mesh_write(mesh, path, FIN_SPACE_LPS) == FIN_ERR_USAGE, ".ply is read-only");
    snprintf(path, sizeof path, "%s/noextension", dir);
    TEST_CHECK(fin_mesh_read(path, &back) == FIN_ERR_USAGE, "no extension");
    fin_log_capture(0);
    TEST_CHECK(test_count_entries(dir) == 4, "only the four good files were written");
    fin_mesh_destroy(&mesh);
}

TEST_MAIN(TEST(test_vtkhdf_round_trip), TEST(test_vtkhdf_ras), TEST(test_surface_io_dispatch), TEST(test_vtkhdf_malformed),
          TEST(test_vtkhdf_atomic), TEST(test_vtkhdf_allocation_torture))
