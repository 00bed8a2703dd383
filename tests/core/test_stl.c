/* test_stl.c: the STL reader and writer (core/stl.c).
 *
 * Golden files: tests/core/fixtures/vtk_{ascii,binary}.stl, written by VTK
 * 9.1's vtkSTLWriter from the fixture surface (7 points) after VTK's
 * vtkTriangleFilter (6 triangles); the reader must merge the 18 facet
 * corners back into the 7 points.  Hand-built binary files cover a header
 * that starts with "solid", -0 against +0, NaN records and bad sizes.
 */
#include "fileio.h"
#include "log.h"
#include "mesh.h"
#include "surface_io.h"
#include "fixture_surface.h"
#include "test.h"

#include <stdio.h>
#include <string.h>

#define FIXTURES "tests/core/fixtures/"

/* Index of the fixture point equal to p (x, y negated when ras), or -1. */
static int fixture_index(const double *p, int ras)
{
    for (int i = 0; i < 7; i++) {
        double x = ras ? 0.0 - fixture_points[i][0] : fixture_points[i][0];
        double y = ras ? 0.0 - fixture_points[i][1] : fixture_points[i][1];
        if (p[0] == x && p[1] == y && p[2] == fixture_points[i][2])
            return i;
    }
    return -1;
}

static void test_stl_fixtures(void)
{
    /* the ASCII file says SPACE=RAS (Slicer's header): read back into LPS */
    const struct {
        const char *path;
        int ras;
    } files[] = {{FIXTURES "vtk_ascii.stl", 1}, {FIXTURES "vtk_binary.stl", 0}};
    for (int f = 0; f < 2; f++) {
        fin_mesh *m = NULL;
        TEST_OK(fin_stl_read(files[f].path, &m));
        TEST_CHECK(m->n_points == 7 && m->n_cells == 6, "%s: %zu points %zu cells, expected 7, 6",
                   files[f].path, m->n_points, m->n_cells);
        TEST_CHECK(strcmp(input_space(m), files[f].ras ? "RAS" : "LPS") == 0, "%s: space %s",
                   files[f].path, input_space(m));
        /* the LPS coordinates are the fixture's negated in x, y for a RAS file */
        int seen[7] = {0};
        for (size_t p = 0; p < 7; p++) {
            int i = fixture_index(m->points + 3 * p, files[f].ras);
            TEST_CHECK(i >= 0, "%s: point %zu (%g %g %g) is not a fixture point", files[f].path, p,
                       m->points[3 * p], m->points[3 * p + 1], m->points[3 * p + 2]);
            seen[i]++;
        }
        for (int i = 0; i < 7; i++)
            TEST_CHECK(seen[i] == 1, "%s: fixture point %d seen %d times", files[f].path, i, seen[i]);
        for (size_t c = 0; c < m->n_cells; c++)
            TEST_CHECK(m->cell_types[c] == FIN_CELL_TRIANGLE, "triangles only");
        fin_mesh_destroy(&m);
    }
}

static void put32(unsigned char *b, uint32_t v)
{
    for (int k = 0; k < 4; k++)
        b[k] = (unsigned char)(v >> (8 * k));
}

static void put_float(unsigned char *b, float f)
{
    uint32_t bits;
    memcpy(&bits, &f, sizeof bits);
    put32(b, bits);
}

/* A binary STL of @p n facets (vertices v[9*n]) with the given header. */
static size_t make_binary(unsigned char *out, const char *header, const float *v, uint32_t n)
{
    memset(out, 0, 84);
    memcpy(out, header, strlen(header));
    put32(out + 80, n);
    for (uint32_t f = 0; f < n; f++) {
        unsigned char *r = out + 84 + 50 * f;
        memset(r, 0, 50);
        for (int k = 0; k < 9; k++)
            put_float(r + 12 + 4 * k, v[9 * f + (uint32_t)k]);
    }
    return 84 + 50 * (size_t)n;
}

static void test_stl_binary_solid_header(void)
{
    /* two triangles sharing an edge; -0 and +0 are the same vertex */
    const float v[18] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 0, 0, 1, 1, 0, -0.0f, 1, 0};
    unsigned char data[84 + 100];
    size_t n = make_binary(data, "solid but binary SPACE=RAS", v, 2);
    const char *path = test_write_file("solid_binary.stl", data, n);
    char copy[1200];
    snprintf(copy, sizeof copy, "%s", path);
    fin_mesh *m = NULL;
    TEST_OK(fin_stl_read(copy, &m));
    TEST_CHECK(m->n_points == 4 && m->n_cells == 2, "merged to 4 points, got %zu", m->n_points);
    TEST_CHECK(fin_mesh_cell_points(m, 1)[2] == 2, "-0 merged with +0");
    TEST_CHECK(strcmp(input_space(m), "RAS") == 0 && m->points[3] == -1.0, "RAS header converted");
    fin_mesh_destroy(&m);
}

static void test_stl_ascii_hand_written(void)
{
    const char *text =
        "solid first\n"
        "  facet normal 0 0 1\n    outer loop\n"
        "      vertex 0 0 0\n      vertex 1 0 0\n      vertex 1 1 0\n      vertex 0 1 0\n"
        "    endloop\n  endfacet\n"
        "  facet normal 0 0 1\n    outer loop\n"
        "      vertex 0 0 0\n      vertex 0 0 0\n      vertex 1 1 0\n"
        "    endloop\n  endfacet\n"
        "endsolid first\n"
        "solid second\n"
        "facet normal 0 0 0 outer loop vertex 1 0 0 vertex 2 0 0 vertex 1 1 0 endloop endfacet\n"
        "endsolid\n";
    const char *path = test_write_file("hand.stl", text, 0);
    char copy[1200];
    snprintf(copy, sizeof copy, "%s", path);
    fin_mesh *m = NULL;
    fin_log_capture(1);
    int status = fin_stl_read(copy, &m);
    fin_log_capture(0);
    TEST_CHECK(status == FIN_OK, "%s", fin_last_error());
    /* the 4-vertex facet is a quad, the degenerate facet is dropped */
    TEST_CHECK(m->n_points == 5 && m->n_cells == 2, "%zu points %zu cells", m->n_points, m->n_cells);
    TEST_CHECK(m->cell_types[0] == FIN_CELL_QUAD && m->cell_types[1] == FIN_CELL_TRIANGLE,
               "quad then triangle");
    TEST_CHECK(strcmp(input_space(m), "LPS") == 0, "no tag: LPS");
    fin_mesh_destroy(&m);
}

/* Round trip: coordinates of every triangle corner come back (ASCII exactly, binary as float). */
static void test_stl_round_trip(void)
{
    const double xyz[] = {0.1, 1.0 / 3.0, -2.5, 1.5, 0.25, 7, 2.0 / 3.0, 9, 1e-3, -1.5, 3.25, 0,
                          4, 6, 6.5};
    const int64_t quad[] = {0, 1, 2, 3}, tri[] = {1, 4, 2};
    fin_mesh *mesh = NULL, *back = NULL;
    TEST_OK(fin_mesh_create(&mesh));
    TEST_OK(fin_mesh_set_points(mesh, 5, xyz));
    TEST_OK(fin_mesh_add_cell(mesh, FIN_CELL_QUAD, 4, quad));
    TEST_OK(fin_mesh_add_cell(mesh, FIN_CELL_TRIANGLE, 3, tri));
    int64_t *t = NULL;
    size_t n_t = 0;
    TEST_OK(fin_mesh_triangulate(mesh, &t, &n_t, NULL));
    const char *dir = test_tmp_dir();
    for (int binary = 0; binary < 2; binary++)
        for (int ras = 0; ras < 2; ras++) {
            char path[1200];
            snprintf(path, sizeof path, "%s/round_%d_%d.stl", dir, binary, ras);
            TEST_OK(fin_stl_write(mesh, path, ras ? FIN_SPACE_RAS : FIN_SPACE_LPS, binary));
            TEST_OK(fin_stl_read(path, &back));
            TEST_CHECK(back->n_cells == n_t && back->n_points == 5, "%s: %zu cells %zu points",
                       path, back->n_cells, back->n_points);
            TEST_CHECK(strcmp(input_space(back), ras ? "RAS" : "LPS") == 0, "%s: space", path);
            for (size_t c = 0; c < n_t; c++)
                for (int k = 0; k < 3; k++) {
                    const double *a = mesh->points + 3 * t[3 * c + (size_t)k];
                    const double *b = back->points + 3 * fin_mesh_cell_points(back, c)[k];
                    for (int j = 0; j < 3; j++) {
                        double expected = binary ? (double)(float)a[j] : a[j];
                        TEST_CHECK(b[j] == expected, "%s: triangle %zu corner %d: %.17g != %.17g",
                                   path, c, k, b[j], expected);
                    }
                }
            fin_mesh_destroy(&back);
        }
    fin_free(t);
    /* RAS binary header says so and holds the negated coordinates */
    char path[1200];
    snprintf(path, sizeof path, "%s/round_1_1.stl", dir);
    char *data = NULL;
    size_t size = 0;
    TEST_OK(fin_file_read_all(path, &data, &size));
    float x;
    memcpy(&x, data + 84 + 12, sizeof x);
    int tagged = strstr(data, "SPACE=RAS") != NULL && strncmp(data, "solid", 5) != 0;
    fin_free(data);
    TEST_CHECK(tagged, "binary header says SPACE=RAS and does not start with 'solid'");
    TEST_CHECK(x == (float)-0.1, "first vertex x negated: %g", (double)x);
    fin_mesh_destroy(&mesh);
}

struct bad_case {
    const char *name;
    const void *data;
    size_t length;
    int status;
    const char *place;
};

static void test_stl_malformed(void)
{
    static unsigned char truncated[84 + 100], nan_record[84 + 100], huge[84 + 50];
    const float v[18] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
    float w[18];
    memcpy(w, v, sizeof w);
    w[13] = 0.0f / 0.0f;
    make_binary(truncated, "binary", v, 2);          /* cut in the second record */
    make_binary(nan_record, "binary", w, 2);
    make_binary(huge, "binary", v, 1);
    put32(huge + 80, 0xffffffffu);                    /* 4 billion declared, 1 there */
    const struct bad_case cases[] = {
        {"empty.stl", "", 0, FIN_ERR_FORMAT, "not an STL file"},
        {"truncated.stl", truncated, 84 + 75, FIN_ERR_FORMAT,
         "header (byte offset 80) says 2 triangles, which need 184 bytes, but the file has 159"},
        {"huge.stl", huge, sizeof huge, FIN_ERR_FORMAT, "says 4294967295 triangles"},
        {"nan.stl", nan_record, sizeof nan_record, FIN_ERR_INPUT,
         "triangle record 1 (byte offset 134): vertex 1 is not finite"},
        {"no_endloop.stl",
         "solid a\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\n"
         "endfacet\nendsolid a\n",
         0, FIN_ERR_FORMAT, "line 7: expected 'vertex' or 'endloop'"},
        {"nan_vertex.stl",
         "solid a\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 nan 0\nvertex 0 1 0\n"
         "endloop\nendfacet\nendsolid a\n",
         0, FIN_ERR_INPUT, "line 5: vertex: value 1 is not finite"},
        {"bad_number.stl",
         "solid a\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0x 0\n", 0,
         FIN_ERR_FORMAT, "line 5: vertex: value 1 is not a number"},
        {"cut.stl", "solid a\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0", 0,
         FIN_ERR_FORMAT, "line 5: unexpected end of file in vertex"},
        {"two_vertices.stl",
         "solid a\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nendloop\n", 0,
         FIN_ERR_FORMAT, "line 6: facet 0 has 2 vertices"},
        {"no_solid.stl", "facet normal 0 0 1\n", 0, FIN_ERR_FORMAT, "not an STL file"},
    };
    fin_log_capture(1);
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++)
        TEST_READ_FAILS(fin_stl_read, cases[i].name, cases[i].data, cases[i].length, cases[i].status,
                        cases[i].place);
    fin_log_capture(0);
}

/* One try of the torture: read, then free what was read. */
static int read_and_free(void *path)
{
    fin_mesh *m = NULL;
    int status = fin_stl_read(path, &m);
    fin_mesh_destroy(&m);
    return status;
}

static void test_stl_allocation_torture(void)
{
    const char *files[] = {FIXTURES "vtk_ascii.stl", FIXTURES "vtk_binary.stl"};
    for (size_t f = 0; f < sizeof files / sizeof files[0]; f++)
        TEST_ALLOC_TORTURE(files[f], 200, read_and_free, (void *)files[f]);
}

TEST_MAIN(TEST(test_stl_fixtures), TEST(test_stl_binary_solid_header),
          TEST(test_stl_ascii_hand_written), TEST(test_stl_round_trip), TEST(test_stl_malformed),
          TEST(test_stl_allocation_torture))
