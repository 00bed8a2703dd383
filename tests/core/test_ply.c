/* test_ply.c: the PLY reader (core/ply.c).
 *
 * Golden files: tests/core/fixtures/vtk_{ascii,binary_le,binary_be}.ply,
 * written by VTK 9.1's vtkPLYWriter from the fixture surface (7 points, a
 * quad, a triangle, a pentagon; comment SPACE=LPS).  Hand-written files add
 * normals, colours, extra vertex and face properties, an element to skip,
 * other list types, RAS, and the malformed inputs.
 */
#include "log.h"
#include "mesh.h"
#include "surface_io.h"
#include "fixture_surface.h"
#include "test.h"

#include <stdio.h>
#include <string.h>

#define FIXTURES "tests/core/fixtures/"

static void test_ply_fixtures(void)
{
    const char *files[] = {FIXTURES "vtk_ascii.ply", FIXTURES "vtk_binary_le.ply",
                           FIXTURES "vtk_binary_be.ply"};
    for (int f = 0; f < 3; f++) {
        fin_mesh *m = NULL;
        TEST_OK(fin_ply_read(files[f], &m));
        TEST_CHECK(m->n_points == 7 && m->n_cells == 5, "%s: %zu points, %zu cells", files[f],
                   m->n_points, m->n_cells);
        /* VTK writes float32: the fixture coordinates are exact in float */
        for (int p = 0; p < 7; p++)
            for (int k = 0; k < 3; k++)
                TEST_CHECK(m->points[3 * p + k] == fixture_points[p][k], "%s: point %d", files[f], p);
        for (int c = 0; c < 5; c++) {
            size_t n = c == 0 ? 4 : 3;
            TEST_CHECK(fin_mesh_cell_size(m, (size_t)c) == n, "%s: cell %d size", files[f], c);
            for (size_t k = 0; k < n; k++)
                TEST_CHECK(fin_mesh_cell_points(m, (size_t)c)[k] == fixture_cells[c][k],
                           "%s: cell %d point %zu", files[f], c, k);
        }
        TEST_CHECK(strcmp(input_space(m), "LPS") == 0, "%s: comment SPACE=LPS", files[f]);
        fin_mesh_destroy(&m);
    }
}

static void test_ply_properties(void)
{
    const char *text =
        "ply\r\n"
        "format ascii 1.0\r\n"
        "comment made by hand SPACE=RAS\r\n"
        "obj_info nothing\r\n"
        "element vertex 4\r\n"
        "property double x\r\nproperty double y\r\nproperty double z\r\n"
        "property float nx\r\nproperty float ny\r\nproperty float nz\r\n"
        "property uchar red\r\nproperty uchar green\r\nproperty uchar blue\r\n"
        "property float quality\r\n"
        "property list uchar int extra\r\n"
        "element edge 1\r\n"
        "property int vertex1\r\nproperty int vertex2\r\n"
        "element face 2\r\n"
        "property int label\r\n"
        "property list ushort uint vertex_index\r\n"
        "end_header\r\n"
        "0 0 0  0 0 1  255 0 0  0.5  2 7 8\r\n"
        "1 0 0  0 0 1  0 255 0  1.5  0\r\n"
        "1 1 0  0 0 1  0 0 255  2.5  1 9\r\n"
        "0 1 0  0.6 0.8 0  9 9 9  3.5  0\r\n"
        "0 1\r\n"
        "7 4 0 1 2 3\r\n"
        "8 3 0 2 3\r\n";
    const char *path = test_write_file("hand.ply", text, 0);
    fin_mesh *m = NULL;
    TEST_OK(fin_ply_read(path, &m));
    TEST_CHECK(m->n_points == 4 && m->n_cells == 2, "%zu points %zu cells", m->n_points, m->n_cells);
    TEST_CHECK(strcmp(input_space(m), "RAS") == 0, "comment SPACE=RAS");
    TEST_CHECK(m->points[3] == -1.0 && m->points[7] == -1.0, "RAS x, y negated");
    const fin_array *normals = fin_mesh_point_array(m, "Normals");
    TEST_CHECK(normals && normals->components == 3 && normals->type == FIN_ARRAY_REAL,
               "nx ny nz -> Normals");
    TEST_CHECK(normals->reals[9] == -0.6 && normals->reals[10] == -0.8 &&
                   normals->reals[11] == 0,
               "normals are vectors: negated with the points (%g %g)", normals->reals[9],
               normals->reals[10]);
    const fin_array *rgb = fin_mesh_point_array(m, "RGB");
    TEST_CHECK(rgb && rgb->type == FIN_ARRAY_INT && rgb->components == 3 && rgb->ints[4] == 255,
               "red green blue -> int RGB");
    const fin_array *quality = fin_mesh_point_array(m, "quality");
    TEST_CHECK(quality && quality->reals[3] == 3.5, "scalar property -> point array");
    const fin_array *label = fin_mesh_cell_array(m, "label");
    TEST_CHECK(label && label->type == FIN_ARRAY_INT && label->ints[0] == 7 && label->ints[1] == 8,
               "face property -> cell array");
    fin_mesh_destroy(&m);
}

static void put(unsigned char **p, const void *v, size_t n, int big)
{
    const unsigned char *b = v;
    for (size_t k = 0; k < n; k++)
        (*p)[k] = big ? b[n - 1 - k] : b[k]; /* the host is little-endian (x86-64, arm64) */
    *p += n;
}

/* A binary file with a hexagon (fan) and char / short / double types. */
static size_t make_binary(unsigned char *out, int big)
{
    const char *header = big ? "ply\nformat binary_big_endian 1.0\n"
                             : "ply\nformat binary_little_endian 1.0\n";
    const char *rest = "element vertex 6\nproperty float32 x\nproperty float32 y\nproperty float64 z\n"
                       "property int16 id\n"
                       "element face 1\nproperty list int8 int32 vertex_indices\n"
                       "property char flag\nend_header\n";
    size_t n = strlen(header);
    memcpy(out, header, n);
    memcpy(out + n, rest, strlen(rest));
    unsigned char *p = out + n + strlen(rest);
    for (int v = 0; v < 6; v++) {
        float x = (float)v, y = (float)(v % 2);
        double z = 0.5 * v;
        short id = (short)(-v);
        put(&p, &x, 4, big);
        put(&p, &y, 4, big);
        put(&p, &z, 8, big);
        put(&p, &id, 2, big);
    }
    signed char count = 6, flag = -3;
    put(&p, &count, 1, big);
    for (int v = 0; v < 6; v++)
        put(&p, &v, 4, big);
    put(&p, &flag, 1, big);
    return (size_t)(p - out);
}

static void test_ply_binary_types(void)
{
    unsigned char data[1024];
    for (int big = 0; big < 2; big++) {
        size_t n = make_binary(data, big);
        const char *path = test_write_file(big ? "be.ply" : "le.ply", data, n);
        fin_mesh *m = NULL;
        TEST_OK(fin_ply_read(path, &m));
        TEST_CHECK(m->n_points == 6 && m->n_cells == 4, "hexagon -> 4 triangles, got %zu",
                   m->n_cells);
        TEST_CHECK(m->points[3 * 5] == 5 && m->points[3 * 5 + 1] == 1 && m->points[3 * 5 + 2] == 2.5,
                   "point 5 (big-endian %d)", big);
        const fin_array *id = fin_mesh_point_array(m, "id");
        TEST_CHECK(id && id->type == FIN_ARRAY_INT && id->ints[5] == -5, "int16 property");
        const fin_array *flag = fin_mesh_cell_array(m, "flag");
        TEST_CHECK(flag && flag->ints[3] == -3, "char face property on every fan triangle");
        const int64_t *t = fin_mesh_cell_points(m, 3);
        TEST_CHECK(t[0] == 0 && t[1] == 4 && t[2] == 5, "fan triangle (0 4 5)");
        fin_mesh_destroy(&m);
    }
}

struct bad_case {
    const char *name;
    const void *data;
    size_t length;
    int status;
    const char *place;
};

#define PLY_HEAD "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n" \
                 "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"

static void test_ply_malformed(void)
{
    static unsigned char cut[1024];
    size_t cut_length = make_binary(cut, 0) - 10;
    const struct bad_case cases[] = {
        {"not_ply.ply", "solid\n", 0, FIN_ERR_FORMAT, "line 1: not a PLY file"},
        {"no_end.ply", "ply\nformat ascii 1.0\nelement vertex 3\n", 0, FIN_ERR_FORMAT,
         "end of file before 'end_header'"},
        {"no_format.ply", "ply\nelement vertex 0\nend_header\n", 0, FIN_ERR_FORMAT,
         "no 'format' line"},
        {"bad_type.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty real x\nend_header\n", 0,
         FIN_ERR_FORMAT, "line 4: unknown property type 'real'"},
        {"no_xyz.ply",
         "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n1\n", 0,
         FIN_ERR_FORMAT, "line 3: element vertex lacks x, y or z"},
        {"huge.ply",
         "ply\nformat ascii 1.0\nelement vertex 2000000000\nproperty float x\nproperty float y\n"
         "property float z\nend_header\n0 0 0\n",
         0, FIN_ERR_FORMAT, "line 3: element vertex declares 2000000000 instances"},
        {"index.ply", PLY_HEAD "0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n", 0, FIN_ERR_INPUT,
         "line 13: face 0: point index 3 out of range [0, 3)"},
        {"nan.ply", PLY_HEAD "0 0 0\n1 nan 0\n0 1 0\n3 0 1 2\n", 0, FIN_ERR_INPUT,
         "vertex 1: coordinate y is not finite"},
        {"short.ply", PLY_HEAD "0 0 0\n1 0 0\n0 1 0\n3 0 1\n", 0, FIN_ERR_FORMAT,
         "file ends inside face 0"},
        {"not_number.ply", PLY_HEAD "0 0 0\n1 0 0\n0 x 0\n3 0 1 2\n", 0, FIN_ERR_FORMAT,
         "line 12: vertex 2: 'x' is not a number"},
        {"fraction_index.ply", PLY_HEAD "0 0 0\n1 0 0\n0 1 0\n3 0 1.5 2\n", 0, FIN_ERR_FORMAT,
         "line 13: face 0: '1.5' is not an integer"},
        {"cut_binary.ply", cut, cut_length, FIN_ERR_FORMAT, "file ends inside face 0"},
        {"face_first.ply",
         "ply\nformat ascii 1.0\nelement face 1\nproperty list uchar int vertex_indices\n"
         "element vertex 1\nproperty float x\nproperty float y\nproperty float z\nend_header\n"
         "0\n0 0 0\n",
         0, FIN_ERR_FORMAT, "line 3: element face before element vertex"},
    };
    fin_log_capture(1);
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++)
        TEST_READ_FAILS(fin_ply_read, cases[i].name, cases[i].data, cases[i].length, cases[i].status,
                        cases[i].place);
    fin_log_capture(0);
}

/* One try of the torture: read, then free what was read. */
static int read_and_free(void *path)
{
    fin_mesh *m = NULL;
    int status = fin_ply_read(path, &m);
    fin_mesh_destroy(&m);
    return status;
}

static void test_ply_allocation_torture(void)
{
    const char *files[] = {FIXTURES "vtk_ascii.ply", FIXTURES "vtk_binary_be.ply"};
    for (size_t f = 0; f < sizeof files / sizeof files[0]; f++)
        TEST_ALLOC_TORTURE(files[f], 200, read_and_free, (void *)files[f]);
}

TEST_MAIN(TEST(test_ply_fixtures), TEST(test_ply_properties), TEST(test_ply_binary_types),
          TEST(test_ply_malformed), TEST(test_ply_allocation_torture))
