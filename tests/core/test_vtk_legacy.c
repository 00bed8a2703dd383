/* test_vtk_legacy.c: the legacy .vtk reader and writer (core/vtk_legacy.c).
 *
 * Golden files: tests/core/fixtures/vtk*.vtk were written by VTK 9.1's own
 * vtkPolyDataWriter / vtkUnstructuredGridWriter (gen_fixtures.py there), in
 * ASCII and binary, file versions 4.2 (old CELLS layout) and 5.1
 * (OFFSETS/CONNECTIVITY).  Every fixture holds the same surface: 7 points,
 * a quad, a triangle and a pentagon (fan-triangulated into 3 triangles on
 * reading), point arrays tag (int) and disp (3 doubles), cell arrays leaflet
 * (int) and thick (double).  Hand-written files cover the attribute
 * keywords, the malformed inputs, and the real Texas TriValve surfaces.
 */
#include "fileio.h"
#include "log.h"
#include "mesh.h"
#include "surface_io.h"
#include "fixture_surface.h"
#include "test.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define FIXTURES "tests/core/fixtures/"

/* The fixture surface, with x and y negated when @p ras (the file was RAS, read as LPS). */
static int check_fixture(const fin_mesh *m, int with_disp, int with_thick, const char **why)
{
    *why = "sizes";
    if (m->n_points != 7 || m->n_cells != 5)
        return 0;
    *why = "points";
    for (int p = 0; p < 7; p++)
        for (int k = 0; k < 3; k++)
            if (m->points[3 * p + k] != fixture_points[p][k])
                return 0;
    *why = "cells";
    for (int c = 0; c < 5; c++) {
        size_t n = c == 0 ? 4 : 3;
        if (fin_mesh_cell_size(m, (size_t)c) != n ||
            m->cell_types[c] != (n == 4 ? FIN_CELL_QUAD : FIN_CELL_TRIANGLE))
            return 0;
        for (size_t k = 0; k < n; k++)
            if (fin_mesh_cell_points(m, (size_t)c)[k] != fixture_cells[c][k])
                return 0;
    }
    *why = "point array tag";
    const fin_array *tag = fin_mesh_point_array(m, "tag");
    if (!tag || tag->type != FIN_ARRAY_INT || tag->components != 1)
        return 0;
    for (int p = 0; p < 7; p++)
        if (tag->ints[p] != p)
            return 0;
    if (with_disp) {
        *why = "point array disp";
        const fin_array *disp = fin_mesh_point_array(m, "disp");
        if (!disp || disp->type != FIN_ARRAY_REAL || disp->components != 3)
            return 0;
        for (int p = 0; p < 7; p++)
            if (disp->reals[3 * p] != 0.5 * p || disp->reals[3 * p + 1] != -p ||
                disp->reals[3 * p + 2] != 0.25 * p)
                return 0;
    }
    *why = "cell array leaflet (the pentagon's 3 triangles keep its value)";
    const fin_array *leaflet = fin_mesh_cell_array(m, "leaflet");
    const int expected[5] = {1, 2, 3, 3, 3};
    if (!leaflet || leaflet->type != FIN_ARRAY_INT)
        return 0;
    for (int c = 0; c < 5; c++)
        if (leaflet->ints[c] != expected[c])
            return 0;
    if (with_thick) {
        *why = "cell array thick";
        const fin_array *thick = fin_mesh_cell_array(m, "thick");
        const double t[5] = {0.39, 0.4, 0.41, 0.41, 0.41};
        if (!thick || thick->type != FIN_ARRAY_REAL)
            return 0;
        for (int c = 0; c < 5; c++)
            if (thick->reals[c] != t[c])
                return 0;
    }
    return 1;
}

/* Negate x, y of points and of 3-component real arrays (undo RAS -> LPS for the comparison). */
static void flip_xy(fin_mesh *m)
{
    for (size_t p = 0; p < m->n_points; p++) {
        m->points[3 * p] = 0.0 - m->points[3 * p];
        m->points[3 * p + 1] = 0.0 - m->points[3 * p + 1];
    }
    for (size_t i = 0; i < m->point_data.count; i++) {
        fin_array *a = m->point_data.items[i];
        if (a->type == FIN_ARRAY_REAL && a->components == 3)
            for (size_t t = 0; t < a->tuples; t++) {
                a->reals[3 * t] = 0.0 - a->reals[3 * t];
                a->reals[3 * t + 1] = 0.0 - a->reals[3 * t + 1];
            }
    }
}

static void test_vtk_fixtures(void)
{
    const struct {
        const char *name;
        int ras;
    } files[] = {{"vtk42_ascii.vtk", 0}, {"vtk42_binary.vtk", 1}, {"vtk51_ascii.vtk", 0},
                 {"vtk51_binary.vtk", 0}};
    for (size_t i = 0; i < sizeof files / sizeof files[0]; i++) {
        fin_mesh *m = NULL;
        const char *why;
        TEST_OK(fin_vtk_legacy_read(FIXTURES "vtk42_ascii.vtk", &m));
        fin_mesh_destroy(&m);
        char path[256];
        snprintf(path, sizeof path, FIXTURES "%s", files[i].name);
        TEST_OK(fin_vtk_legacy_read(path, &m));
        TEST_CHECK(strcmp(input_space(m), files[i].ras ? "RAS" : "LPS") == 0,
                   "%s: input_space %s", path, input_space(m));
        if (files[i].ras)
            flip_xy(m);
        int ok = check_fixture(m, 1, 1, &why);
        fin_mesh_destroy(&m);
        TEST_CHECK(ok, "%s: %s differ from the fixture", path, why);
    }
}

/* Unstructured grids (a line cell in between is skipped; its cell data go with it). */
static void test_vtk_grid_fixtures(void)
{
    const char *files[] = {FIXTURES "vtk42_grid_binary.vtk", FIXTURES "vtk51_grid_ascii.vtk"};
    fin_log_capture(1);
    for (size_t i = 0; i < 2; i++) {
        fin_mesh *m = NULL;
        const char *why;
        int status = fin_vtk_legacy_read(files[i], &m);
        TEST_CHECK(status == FIN_OK, "%s: %s", files[i], fin_last_error());
        int ok = check_fixture(m, 0, 0, &why);
        fin_mesh_destroy(&m);
        TEST_CHECK(ok, "%s: %s differ from the fixture", files[i], why);
    }
    fin_log_capture(0);
}

/* Grid cell types: pixel (8) becomes a quad in ring order, a strip (6) triangles, a tetra is skipped. */
static void test_vtk_grid_types(void)
{
    const char *text =
        "# vtk DataFile Version 2.0\n"
        "grid SPACE=RAS\n"
        "ASCII\n"
        "DATASET UNSTRUCTURED_GRID\n"
        "POINTS 5 double\n"
        "0 0 0 1 0 0 0 1 0 1 1 0 0 0 1\n"
        "CELLS 3 16\n"
        "4 0 1 2 3\n"
        "4 0 1 2 4\n"
        "5 0 1 2 3 4\n"
        "CELL_TYPES 3\n"
        "8\n10\n6\n"
        "CELL_DATA 3\n"
        "NORMALS n float\n"
        "0 0 1  0 0 2  0 0 3\n";
    const char *path = test_write_file("grid.vtk", text, 0);
    fin_mesh *m = NULL;
    fin_log_capture(1);
    int status = fin_vtk_legacy_read(path, &m);
    fin_log_capture(0);
    TEST_CHECK(status == FIN_OK, "%s", fin_last_error());
    TEST_CHECK(m->n_cells == 4, "pixel + 3 strip triangles, got %zu", m->n_cells);
    const int64_t *q = fin_mesh_cell_points(m, 0);
    TEST_CHECK(m->cell_types[0] == FIN_CELL_QUAD && q[0] == 0 && q[1] == 1 && q[2] == 3 && q[3] == 2,
               "pixel 0 1 2 3 -> quad 0 1 3 2");
    const fin_array *n = fin_mesh_cell_array(m, "n");
    TEST_CHECK(n && n->reals[2] == 1 && n->reals[5] == 3 && n->reals[11] == 3,
               "cell data skip the tetra");
    TEST_CHECK(strcmp(input_space(m), "RAS") == 0 && m->points[3] == -1.0, "RAS grid to LPS");
    fin_mesh_destroy(&m);
}

/* Every VTK value type in a binary file (VTK 9.1 writes long as 8 bytes, vtkIdType as 4). */
static void test_vtk_binary_types(void)
{
    const char *names[] = {"long", "idtype", "ulong", "longlong", "schar", "ushort",
                           "short", "uint", "int", "uchar", "float", "double"};
    fin_mesh *m = NULL;
    TEST_OK(fin_vtk_legacy_read(FIXTURES "vtk51_types_binary.vtk", &m));
    for (size_t i = 0; i < sizeof names / sizeof names[0]; i++) {
        const fin_array *a = fin_mesh_point_array(m, names[i]);
        int real = strcmp(names[i], "float") == 0 || strcmp(names[i], "double") == 0;
        int first = names[i][0] == 'u' ? 5 : -5;
        int ok = a && a->tuples == 2 && a->type == (real ? FIN_ARRAY_REAL : FIN_ARRAY_INT) &&
                 (real ? a->reals[0] == first && a->reals[1] == 7
                       : a->ints[0] == first && a->ints[1] == 7);
        if (!ok)
            fin_mesh_destroy(&m);
        TEST_CHECK(ok, "array %s: type or values differ", names[i]);
    }
    fin_mesh_destroy(&m);
}

/* TRIANGLE_STRIPS (3 2 0 1) -> triangles (3 2 0) and (0 2 1): the odd one flipped. */
static void test_vtk_strips(void)
{
    fin_mesh *m = NULL;
    TEST_OK(fin_vtk_legacy_read(FIXTURES "vtk42_strips_ascii.vtk", &m));
    TEST_CHECK(m->n_cells == 7, "7 cells, got %zu", m->n_cells);
    const int64_t *a = fin_mesh_cell_points(m, 5), *b = fin_mesh_cell_points(m, 6);
    TEST_CHECK(a[0] == 3 && a[1] == 2 && a[2] == 0 && b[0] == 0 && b[1] == 2 && b[2] == 1,
               "strip triangles (%lld %lld %lld) (%lld %lld %lld)", (long long)a[0],
               (long long)a[1], (long long)a[2], (long long)b[0], (long long)b[1], (long long)b[2]);
    const fin_array *leaflet = fin_mesh_cell_array(m, "leaflet");
    TEST_CHECK(leaflet->ints[5] == 4 && leaflet->ints[6] == 4, "strip cell data follow");
    fin_mesh_destroy(&m);
}

/* Every attribute keyword, verts/lines before the polygons, names with %20, many types. */
static void test_vtk_attributes(void)
{
    const char *text =
        "# vtk DataFile Version 3.0\n"
        "hand written SPACE=LPS\n"
        "ASCII\n"
        "DATASET POLYDATA\n"
        "FIELD FieldData 1\n"
        "comment 1 1 int\n"
        "7\n"
        "POINTS 6 float\n"
        "0 0 0  1 0 0  1 1 0\n"
        "0 1 0  2 0 0  2 1 0\n"
        "VERTICES 1 2\n"
        "1 0\n"
        "LINES 1 3\n"
        "2 0 1\n"
        "POLYGONS 3 16\n"
        "6 0 1 4 5 2 3\n"
        "3 0 0 1\n"     /* degenerate: dropped */
        "4 1 4 5 2\n"
        "CELL_DATA 5\n"
        "SCALARS cell%20id short 1\n"
        "LOOKUP_TABLE default\n"
        "10 11 12 13 14\n"
        "POINT_DATA 6\n"
        "SCALARS temperature double\n"
        "LOOKUP_TABLE my_table\n"
        "0.5 1.5 2.5 3.5 4.5 5.5\n"
        "LOOKUP_TABLE my_table 2\n"
        "0 0 0 1  1 1 1 1\n"
        "VECTORS velocity float\n"
        "1 2 3  4 5 6  7 8 9  10 11 12  13 14 15  16 17 18\n"
        "NORMALS n double\n"
        "0 0 1 0 0 1 0 0 1 0 0 1 0 0 1 0 0 1\n"
        "METADATA\n"
        "INFORMATION 0\n"
        "\n"
        "COLOR_SCALARS rgb 3\n"
        "1 0 0 0 1 0 0 0 1 1 1 0 0 1 1 1 0 1\n"
        "TEXTURE_COORDINATES uv 2 float\n"
        "0 0 1 0 1 1 0 1 0.5 0.5 0.25 0.75\n"
        "FIELD more 2\n"
        "big 1 6 vtktypeint64\n"
        "1 2 3 4 5 6\n"
        "flags 2 6 unsigned_char\n"
        "0 1 1 0 0 0 1 1 0 1 1 1\n";
    const char *path = test_write_file("attributes.vtk", text, 0);
    fin_mesh *m = NULL;
    fin_log_capture(1);
    int status = fin_vtk_legacy_read(path, &m);
    fin_log_capture(0);
    TEST_CHECK(status == FIN_OK, "read: %s", fin_last_error());
    /* hexagon -> 4 fan triangles; degenerate dropped; quad kept */
    TEST_CHECK(m->n_cells == 5, "5 cells, got %zu", m->n_cells);
    TEST_CHECK(m->cell_types[4] == FIN_CELL_QUAD, "last cell is the quad");
    const fin_array *id = fin_mesh_cell_array(m, "cell id");
    TEST_CHECK(id && id->type == FIN_ARRAY_INT, "short scalars -> int cell array 'cell id'");
    /* file cells: 0 vertex, 1 line, 2 hexagon, 3 degenerate, 4 quad */
    TEST_CHECK(id->ints[0] == 12 && id->ints[3] == 12 && id->ints[4] == 14,
               "cell data skip verts and lines: %d %d %d", id->ints[0], id->ints[3], id->ints[4]);
    const fin_array *t = fin_mesh_point_array(m, "temperature");
    TEST_CHECK(t && t->type == FIN_ARRAY_REAL && t->reals[5] == 5.5, "scalars with a named table");
    const fin_array *v = fin_mesh_point_array(m, "velocity");
    TEST_CHECK(v && v->components == 3 && v->reals[17] == 18, "vectors");
    TEST_CHECK(fin_mesh_point_array(m, "n") != NULL, "normals after METADATA");
    const fin_array *rgb = fin_mesh_point_array(m, "rgb");
    TEST_CHECK(rgb && rgb->components == 3 && rgb->type == FIN_ARRAY_REAL, "ascii color scalars");
    const fin_array *uv = fin_mesh_point_array(m, "uv");
    TEST_CHECK(uv && uv->components == 2 && uv->reals[11] == 0.75, "texture coordinates");
    const fin_array *big = fin_mesh_point_array(m, "big");
    TEST_CHECK(big && big->type == FIN_ARRAY_INT && big->ints[5] == 6, "vtktypeint64 -> int");
    const fin_array *flags = fin_mesh_point_array(m, "flags");
    TEST_CHECK(flags && flags->components == 2 && flags->ints[11] == 1, "unsigned_char pairs");
    TEST_CHECK(strcmp(input_space(m), "LPS") == 0, "SPACE=LPS");
    fin_mesh_destroy(&m);
}

/* A mesh with awkward doubles: written and read back exactly (ASCII too: %.17g). */
static int build_mesh(fin_mesh **out)
{
    const double xyz[] = {0.1, 1.0 / 3.0, -2.5e10, 1e-300, 7, 8, 2.0 / 3.0, -0.0, 1e300,
                          -1.5, 3.25, 0, 5e-324, 6, 6.5};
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
        a->reals[k] = 0.1 * (double)k - 0.7;
    FIN_TRY(fin_mesh_add_point_array(mesh, "free edge", FIN_ARRAY_INT, 1, &a));
    a->ints[2] = 1;
    a->ints[4] = -2147483647 - 1;
    FIN_TRY(fin_mesh_add_cell_array(mesh, "leaflet", FIN_ARRAY_INT, 1, &a));
    a->ints[0] = 1;
    a->ints[1] = 3;
    FIN_TRY(fin_mesh_add_cell_array(mesh, "strain", FIN_ARRAY_REAL, 2, &a));
    a->reals[0] = 0.123456789012345678;
    a->reals[3] = -1e-17;
    *out = mesh;
    return FIN_OK;
cleanup:
    fin_mesh_destroy(&mesh);
    return status;
}

/* Bitwise equality of points, cells and arrays. */
static int same_mesh(const fin_mesh *a, const fin_mesh *b, const char **why)
{
    *why = "sizes";
    if (a->n_points != b->n_points || a->n_cells != b->n_cells)
        return 0;
    *why = "points";
    for (size_t k = 0; k < 3 * a->n_points; k++)
        if (a->points[k] != b->points[k])
            return 0;
    *why = "cells";
    for (size_t c = 0; c <= a->n_cells; c++)
        if (a->offsets[c] != b->offsets[c])
            return 0;
    for (size_t k = 0; k < (size_t)a->offsets[a->n_cells]; k++)
        if (a->connectivity[k] != b->connectivity[k])
            return 0;
    for (size_t c = 0; c < a->n_cells; c++)
        if (a->cell_types[c] != b->cell_types[c])
            return 0;
    for (int s = 0; s < 2; s++) {
        const fin_array_list *la = s ? &a->cell_data : &a->point_data;
        *why = "arrays";
        for (size_t i = 0; i < la->count; i++) {
            const fin_array *x = la->items[i];
            const fin_array *y = s ? fin_mesh_cell_array(b, x->name) : fin_mesh_point_array(b, x->name);
            if (!y || y->type != x->type || y->components != x->components || y->tuples != x->tuples)
                return 0;
            size_t n = x->tuples * (size_t)x->components;
            for (size_t k = 0; k < n; k++)
                if (x->type == FIN_ARRAY_INT ? x->ints[k] != y->ints[k] : x->reals[k] != y->reals[k])
                    return 0;
        }
    }
    return 1;
}

static void test_vtk_round_trip(void)
{
    fin_mesh *mesh = NULL, *back = NULL;
    TEST_OK(build_mesh(&mesh));
    const char *dir = test_tmp_dir();
    for (int binary = 0; binary < 2; binary++)
        for (int ras = 0; ras < 2; ras++) {
            char path[1200];
            const char *why;
            snprintf(path, sizeof path, "%s/round_%d_%d.vtk", dir, binary, ras);
            TEST_OK(fin_vtk_legacy_write(mesh, path, ras ? FIN_SPACE_RAS : FIN_SPACE_LPS, binary));
            TEST_OK(fin_vtk_legacy_read(path, &back));
            TEST_CHECK(strcmp(input_space(back), ras ? "RAS" : "LPS") == 0, "input_space");
            int same = same_mesh(mesh, back, &why);
            fin_mesh_destroy(&back);
            TEST_CHECK(same, "%s: %s differ after the round trip (binary %d, RAS %d)", path, why,
                       binary, ras);
        }
    /* RAS output holds negated x, y (and title SPACE=RAS) */
    char path[1200];
    snprintf(path, sizeof path, "%s/round_0_1.vtk", dir);
    char *data = NULL;
    TEST_OK(fin_file_read_all(path, &data, NULL));
    int tagged = strstr(data, "SPACE=RAS\n") != NULL;
    const char *points = strstr(data, "POINTS 5 double\n");
    double x = 0, y = 0, z = 0;
    if (points)
        sscanf(points + 16, "%lf %lf %lf", &x, &y, &z);
    fin_free(data);
    TEST_CHECK(tagged, "RAS file's title says SPACE=RAS");
    TEST_CHECK(x == -0.1 && y == -1.0 / 3.0 && z == -2.5e10, "RAS point 0 = (%g %g %g)", x, y, z);
    /* a mesh that cannot be written leaves no file */
    mesh->points[4] = 0.0 / 0.0;
    snprintf(path, sizeof path, "%s/nan.vtk", dir);
    fin_log_capture(1);
    int status = fin_vtk_legacy_write(mesh, path, FIN_SPACE_LPS, 0);
    fin_log_capture(0);
    TEST_CHECK(status == FIN_ERR_INPUT && !test_file_exists(path), "NaN point refused, no file");
    fin_mesh_destroy(&mesh);
}

struct bad_case {
    const char *name;
    const char *text;
    size_t length; /* 0: strlen */
    int status;
    const char *place; /* must appear in the message */
};

#define HEAD "# vtk DataFile Version 4.2\nt\nASCII\nDATASET POLYDATA\n"
#define BHEAD "# vtk DataFile Version 4.2\nt\nBINARY\nDATASET POLYDATA\n"

static void test_vtk_malformed(void)
{
    static const char binary_cells[] = BHEAD "POINTS 3 float\n"
        "\0\0\0\0\0\0\0\0\0\0\0\0" "\x3f\x80\0\0\0\0\0\0\0\0\0\0" "\0\0\0\0\x3f\x80\0\0\0\0\0\0"
        "\nPOLYGONS 1 4\n\0\0\0\x03\0\0\0\0\0\0\0\x01\0\0\0\x09\n";
    static const char binary_nan[] = BHEAD "POINTS 1 float\n\x7f\xc0\0\0\0\0\0\0\0\0\0\0\n";
    const struct bad_case cases[] = {
        {"empty.vtk", "", 0, FIN_ERR_FORMAT, "line 1"},
        {"not_vtk.vtk", "solid x\n", 0, FIN_ERR_FORMAT, "line 1: not a legacy VTK file"},
        {"truncated_points.vtk", HEAD "POINTS 3 float\n0 0 0 1 1 1\n", 0, FIN_ERR_FORMAT,
         "POINTS declares 9 values"},
        {"cut_points.vtk", HEAD "POINTS 3 float\n0 0 0 1 1 1 2 2 x\n", 0, FIN_ERR_FORMAT,
         "line 6: POINTS: value 8 is not a number"},
        {"nan_point.vtk", HEAD "POINTS 2 float\n0 0 0\n1 nan 1\n", 0, FIN_ERR_INPUT,
         "line 7: POINTS: value 4 is not finite"},
        {"inf_point.vtk", HEAD "POINTS 1 double\ninf 0 0\n", 0, FIN_ERR_INPUT, "line 6"},
        {"huge_points.vtk", HEAD "POINTS 1000000000000 float\n0 0 0\n", 0, FIN_ERR_FORMAT,
         "declares 3000000000000 values"},
        {"overflow_points.vtk", HEAD "POINTS 6148914691236517206 float\n0 0 0\n", 0,
         FIN_ERR_FORMAT, "overflows"},
        {"index_range.vtk", HEAD "POINTS 3 float\n0 0 0 1 0 0 0 1 0\nPOLYGONS 2 8\n3 0 1 2\n3 0 1 7\n",
         0, FIN_ERR_INPUT, "line 9: POLYGONS cell 1: point index 7 out of range [0, 3)"},
        {"negative_index.vtk", HEAD "POINTS 3 float\n0 0 0 1 0 0 0 1 0\nPOLYGONS 1 4\n3 0 -1 2\n",
         0, FIN_ERR_INPUT, "line 8: POLYGONS cell 0: point index -1"},
        {"wrong_size.vtk", HEAD "POINTS 3 float\n0 0 0 1 0 0 0 1 0\nPOLYGONS 2 9\n3 0 1 2\n3 0 1 2\n",
         0, FIN_ERR_FORMAT, "unexpected end of file in POLYGONS: 8 of 9 values read"},
        {"wrong_count.vtk", HEAD "POINTS 3 float\n0 0 0 1 0 0 0 1 0\nPOLYGONS 1 5\n3 0 1 2 0\n",
         0, FIN_ERR_FORMAT, "use 4 values but the header says 5"},
        {"counts_overrun.vtk", HEAD "POINTS 3 float\n0 0 0 1 0 0 0 1 0\nPOLYGONS 3 4\n3 0 1 2\n",
         0, FIN_ERR_FORMAT, "line 7: POLYGONS cell 1: bad point count"},
        {"huge_cells.vtk", HEAD "POINTS 3 float\n0 0 0 1 0 0 0 1 0\nPOLYGONS 100000000 400000000\n", 0,
         FIN_ERR_FORMAT, "POLYGONS declares 400000000 values"},
        {"bad_offsets.vtk",
         HEAD "POINTS 3 float\n0 0 0 1 0 0 0 1 0\nPOLYGONS 2 3\nOFFSETS vtktypeint64\n0 4\n"
              "CONNECTIVITY vtktypeint64\n0 1 2\n",
         0, FIN_ERR_FORMAT, "OFFSETS value 1"},
        {"unknown_keyword.vtk", HEAD "POINTS 1 float\n0 0 0\nBANANAS 3\n", 0, FIN_ERR_FORMAT,
         "line 7: unknown keyword 'BANANAS'"},
        {"unknown_type.vtk", HEAD "POINTS 1 quaternion\n0 0 0\n", 0, FIN_ERR_FORMAT,
         "unknown data type 'quaternion'"},
        {"dataset.vtk", "# vtk DataFile Version 4.2\nt\nASCII\nDATASET STRUCTURED_POINTS\n", 0,
         FIN_ERR_FORMAT, "STRUCTURED_POINTS is not supported"},
        {"point_data_count.vtk", HEAD "POINTS 1 float\n0 0 0\nPOINT_DATA 2\n", 0, FIN_ERR_FORMAT,
         "line 7: POINT_DATA 2 but the file has 1 points"},
        {"field_tuples.vtk", HEAD "POINTS 1 float\n0 0 0\nPOINT_DATA 1\nFIELD f 1\na 1 2 int\n1 2\n",
         0, FIN_ERR_FORMAT, "line 9: field array a has 2 tuples"},
        {"cell_data_count.vtk",
         HEAD "POINTS 3 float\n0 0 0 1 0 0 0 1 0\nPOLYGONS 1 4\n3 0 1 2\nCELL_DATA 2\n"
              "SCALARS s int\nLOOKUP_TABLE default\n1 2\n",
         0, FIN_ERR_FORMAT, "cell array s has 2 tuples, expected 1"},
        {"grid_types.vtk",
         "# vtk DataFile Version 4.2\nt\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 3 float\n"
         "0 0 0 1 0 0 0 1 0\nCELLS 1 4\n3 0 1 2\nCELL_TYPES 2\n5 5\n",
         0, FIN_ERR_FORMAT, "CELL_TYPES has 2 entries for 1 CELLS"},
        {"grid_size.vtk",
         "# vtk DataFile Version 4.2\nt\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 4 float\n"
         "0 0 0 1 0 0 0 1 0 1 1 0\nCELLS 1 5\n4 0 1 2 3\nCELL_TYPES 1\n5\n",
         0, FIN_ERR_FORMAT, "CELLS cell 0: type 5 with 4 points"},
        {"binary_truncated.vtk", BHEAD "POINTS 3 float\n\0\0\0\0\0\0\0\0\0\0", sizeof BHEAD + 24,
         FIN_ERR_FORMAT, "POINTS truncated: needs 36 bytes"},
        {"binary_huge.vtk", BHEAD "POINTS 100000000 double\n\0\0\0\0", sizeof BHEAD + 28,
         FIN_ERR_FORMAT, "needs 2400000000 bytes"},
        {"binary_index.vtk", binary_cells, sizeof binary_cells - 1, FIN_ERR_INPUT,
         "byte offset 130: POLYGONS cell 0: point index 9"},
        {"binary_nan.vtk", binary_nan, sizeof binary_nan - 1, FIN_ERR_INPUT,
         "byte offset 68: POINTS: value 0 is not finite"},
    };
    fin_log_capture(1);
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++)
        TEST_READ_FAILS(fin_vtk_legacy_read, cases[i].name, cases[i].text, cases[i].length, cases[i].status,
                        cases[i].place);
    fin_log_capture(0);
}

/* One try of the torture: read, then free what was read. */
static int read_and_free(void *path)
{
    fin_mesh *m = NULL;
    int status = fin_vtk_legacy_read(path, &m);
    fin_mesh_destroy(&m);
    return status;
}

/* Fail every allocation in turn: each failure is reported and nothing leaks. */
static void test_vtk_allocation_torture(void)
{
    const char *files[] = {FIXTURES "vtk42_binary.vtk", FIXTURES "vtk51_ascii.vtk",
                           FIXTURES "vtk42_grid_binary.vtk"};
    for (size_t f = 0; f < sizeof files / sizeof files[0]; f++)
        TEST_ALLOC_TORTURE(files[f], 400, read_and_free, (void *)files[f]);
}

static long count_ones(const fin_array *a)
{
    long n = 0;
    for (size_t k = 0; k < a->tuples; k++)
        n += a->ints[k] == 1;
    return n;
}

/* The real Texas TriValve surfaces (skipped when ../shared/data is absent). */
static void test_vtk_texas_trivalve(void)
{
    const char *found = test_shared_data("texas-trivalve-1.1/healthy/reference.vtk");
    if (!found) {
        test_skip("../shared/data/texas-trivalve-1.1 is absent");
        return;
    }
    char path[1100];
    snprintf(path, sizeof path, "%s", found);
    fin_mesh *m = NULL;
    clock_t start = clock();
    TEST_OK(fin_vtk_legacy_read(path, &m));
    double seconds = (double)(clock() - start) / CLOCKS_PER_SEC;
    /* CPU time (not wall time: the machine is shared): measured 0.004 s.  Not
     * under valgrind, which runs code some 40 times slower. */
    const char *preload = getenv("LD_PRELOAD");
    int timed = !(preload && strstr(preload, "vgpreload"));
    if (timed && seconds >= 0.1)
        fin_mesh_destroy(&m);
    TEST_CHECK(!timed || seconds < 0.1, "reading %s took %.3f s of CPU", path, seconds);
    TEST_CHECK(m->n_points == 8587 && m->n_cells == 8283, "healthy reference: %zu points, %zu cells",
               m->n_points, m->n_cells);
    for (size_t c = 0; c < m->n_cells; c++)
        TEST_CHECK(m->cell_types[c] == FIN_CELL_QUAD, "cell %zu is not a quad", c);
    const fin_array *leaflet = fin_mesh_cell_array(m, "leaflet");
    const fin_array *annulus = fin_mesh_point_array(m, "annulus");
    const fin_array *free_edge = fin_mesh_point_array(m, "free_edge");
    TEST_CHECK(leaflet && leaflet->type == FIN_ARRAY_INT, "cell int array leaflet");
    TEST_CHECK(annulus && annulus->type == FIN_ARRAY_INT && count_ones(annulus) == 244,
               "annulus has 244 ones");
    TEST_CHECK(free_edge && free_edge->type == FIN_ARRAY_INT && count_ones(free_edge) == 364,
               "free_edge has 364 ones");
    int low = 99, high = -99;
    for (size_t c = 0; c < leaflet->tuples; c++) {
        low = leaflet->ints[c] < low ? leaflet->ints[c] : low;
        high = leaflet->ints[c] > high ? leaflet->ints[c] : high;
    }
    TEST_CHECK(low == 1 && high == 3, "three leaflets, got %d..%d", low, high);
    TEST_CHECK(strcmp(input_space(m), "LPS") == 0, "no tag: LPS");
    fin_mesh_destroy(&m);

    found = test_shared_data("texas-trivalve-1.1/healthy/target.vtk");
    TEST_CHECK(found != NULL, "healthy/target.vtk present");
    snprintf(path, sizeof path, "%s", found);
    TEST_OK(fin_vtk_legacy_read(path, &m));
    TEST_CHECK(m->n_points == 12873 && m->n_cells == 24849, "healthy target: %zu points, %zu cells",
               m->n_points, m->n_cells);
    for (size_t c = 0; c < m->n_cells; c++)
        TEST_CHECK(m->cell_types[c] == FIN_CELL_TRIANGLE, "cell %zu is not a triangle", c);
    fin_mesh_destroy(&m);

    const char *diseased[] = {"texas-trivalve-1.1/diseased/reference.vtk",
                              "texas-trivalve-1.1/diseased/target.vtk"};
    const size_t points[] = {10883, 16275}, cells[] = {10520, 31559};
    for (int i = 0; i < 2; i++) {
        found = test_shared_data(diseased[i]);
        TEST_CHECK(found != NULL, "%s present", diseased[i]);
        snprintf(path, sizeof path, "%s", found);
        TEST_OK(fin_vtk_legacy_read(path, &m));
        TEST_CHECK(m->n_points == points[i] && m->n_cells == cells[i], "%s: %zu points, %zu cells",
                   path, m->n_points, m->n_cells);
        fin_mesh_destroy(&m);
    }
}

TEST_MAIN(TEST(test_vtk_fixtures), TEST(test_vtk_grid_fixtures), TEST(test_vtk_grid_types),
          TEST(test_vtk_binary_types), TEST(test_vtk_strips),
          TEST(test_vtk_attributes), TEST(test_vtk_round_trip), TEST(test_vtk_malformed),
          TEST(test_vtk_allocation_torture), TEST(test_vtk_texas_trivalve))
