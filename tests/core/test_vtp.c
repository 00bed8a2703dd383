/* test_vtp.c: the VTK XML PolyData reader (core/vtp.c) and base64 (core/base64.c).
 *
 * Golden files: tests/core/fixtures/vtk_*.vtp, written by VTK 9.1's
 * vtkXMLPolyDataWriter (gen_fixtures.py there) in every mode: ascii, inline
 * base64 binary, appended raw and base64, zlib-compressed with 64-byte
 * blocks (so arrays span several blocks), UInt32 and UInt64 headers, big and
 * little endian, with a SPACE field-data string (LPS, RAS) and with strips.
 * Every one holds the fixture surface (7 points, quad + triangle + pentagon,
 * arrays tag, disp, leaflet, thick).  Hand-written files cover pieces,
 * entities, comments and the malformed inputs.
 */
#include "base64.h"
#include "fileio.h"
#include "log.h"
#include "mesh.h"
#include "surface_io.h"
#include "fixture_surface.h"
#include "test.h"

#include <stdio.h>
#include <string.h>

#define FIXTURES "tests/core/fixtures/"

/* The fixture surface (x, y negated when the file said RAS). */
static int check_fixture(const fin_mesh *m, int ras, const char **why)
{
    *why = "sizes";
    if (m->n_points != 7 || m->n_cells < 5)
        return 0;
    *why = "points";
    for (int p = 0; p < 7; p++)
        for (int k = 0; k < 3; k++) {
            double e = fixture_points[p][k];
            if (ras && k < 2)
                e = 0.0 - e;
            if (m->points[3 * p + k] != e)
                return 0;
        }
    *why = "cells";
    for (int c = 0; c < 5; c++) {
        size_t n = c == 0 ? 4 : 3;
        if (fin_mesh_cell_size(m, (size_t)c) != n)
            return 0;
        for (size_t k = 0; k < n; k++)
            if (fin_mesh_cell_points(m, (size_t)c)[k] != fixture_cells[c][k])
                return 0;
    }
    *why = "point arrays";
    const fin_array *tag = fin_mesh_point_array(m, "tag");
    const fin_array *disp = fin_mesh_point_array(m, "disp");
    if (!tag || tag->type != FIN_ARRAY_INT || !disp || disp->type != FIN_ARRAY_REAL ||
        disp->components != 3)
        return 0;
    for (int p = 0; p < 7; p++) {
        double sign = ras ? -1 : 1;
        if (tag->ints[p] != p || disp->reals[3 * p] != sign * 0.5 * p ||
            disp->reals[3 * p + 1] != sign * -p || disp->reals[3 * p + 2] != 0.25 * p)
            return 0;
    }
    *why = "cell arrays";
    const fin_array *leaflet = fin_mesh_cell_array(m, "leaflet");
    const fin_array *thick = fin_mesh_cell_array(m, "thick");
    const int l[5] = {1, 2, 3, 3, 3};
    const double t[5] = {0.39, 0.4, 0.41, 0.41, 0.41};
    if (!leaflet || leaflet->type != FIN_ARRAY_INT || !thick || thick->type != FIN_ARRAY_REAL)
        return 0;
    for (int c = 0; c < 5; c++)
        if (leaflet->ints[c] != l[c] || thick->reals[c] != t[c])
            return 0;
    return 1;
}

static void test_vtp_fixtures(void)
{
    const struct {
        const char *name;
        int ras;
    } files[] = {
        {"vtk_ascii.vtp", 0},
        {"vtk_binary.vtp", 0},
        {"vtk_binary_zlib_uint64.vtp", 0},
        {"vtk_appended_raw.vtp", 1},
        {"vtk_appended_raw_zlib.vtp", 0},
        {"vtk_appended_base64_zlib_bigendian.vtp", 1},
        {"vtk_appended_base64_uint64.vtp", 0},
        {"vtk_strips_binary.vtp", 0},
    };
    for (size_t i = 0; i < sizeof files / sizeof files[0]; i++) {
        char path[256];
        const char *why;
        snprintf(path, sizeof path, FIXTURES "%s", files[i].name);
        fin_mesh *m = NULL;
        TEST_OK(fin_vtp_read(path, &m));
        int ok = check_fixture(m, files[i].ras, &why);
        const char *space = input_space(m);
        int strips_ok = 1;
        if (strstr(path, "strips")) {
            const int64_t *a = fin_mesh_cell_points(m, 5), *b = fin_mesh_cell_points(m, 6);
            strips_ok = m->n_cells == 7 && a[0] == 3 && a[1] == 2 && a[2] == 0 && b[0] == 0 &&
                        b[1] == 2 && b[2] == 1 && fin_mesh_cell_array(m, "leaflet")->ints[6] == 4;
        } else {
            strips_ok = m->n_cells == 5;
        }
        int space_ok = strcmp(space, files[i].ras ? "RAS" : "LPS") == 0;
        fin_mesh_destroy(&m);
        TEST_CHECK(ok, "%s: %s differ from the fixture", path, why);
        TEST_CHECK(strips_ok, "%s: strips", path);
        TEST_CHECK(space_ok, "%s: input_space %s", path, space);
    }
}

/* Two pieces, an entity in a name, a comment inside the data, InformationKey children. */
static void test_vtp_pieces(void)
{
    const char *text =
        "<?xml version=\"1.0\"?>\n"
        "<!-- two pieces -->\n"
        "<VTKFile type=\"PolyData\" version=\"1.0\">\n"
        " <PolyData>\n"
        "  <Piece NumberOfPoints=\"3\" NumberOfPolys=\"1\">\n"
        "   <PointData><DataArray type=\"Float32\" Name=\"a&amp;b\" format=\"ascii\">1 2 <!-- x --> 3"
        "<InformationKey name=\"k\"><Value index=\"0\">99</Value></InformationKey></DataArray>"
        "</PointData>\n"
        "   <CellData><DataArray type='UInt8' Name='id' format='ascii'>7</DataArray></CellData>\n"
        "   <Points><DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">"
        "0 0 0 1 0 0 0 1 0</DataArray></Points>\n"
        "   <Polys><DataArray type=\"Int32\" Name=\"connectivity\" format=\"ascii\">0 1 2</DataArray>\n"
        "    <DataArray type=\"Int32\" Name=\"offsets\" format=\"ascii\">3</DataArray></Polys>\n"
        "  </Piece>\n"
        "  <Piece NumberOfPoints=\"4\" NumberOfPolys=\"1\" NumberOfLines=\"1\">\n"
        "   <PointData><DataArray type=\"Float32\" Name=\"a&amp;b\" format=\"ascii\">4 5 6 7"
        "</DataArray><DataArray type=\"Int8\" Name=\"only here\" format=\"ascii\">1 1 1 1"
        "</DataArray></PointData>\n"
        "   <CellData><DataArray type='UInt8' Name='id' format='ascii'>8 9</DataArray></CellData>\n"
        "   <Points><DataArray type=\"Float32\" NumberOfComponents=\"3\" format=\"ascii\">"
        "0 0 1 1 0 1 1 1 1 0 1 1</DataArray></Points>\n"
        "   <Polys><DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">0 1 2 3</DataArray>\n"
        "    <DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">4</DataArray></Polys>\n"
        "  </Piece>\n"
        " </PolyData>\n"
        "</VTKFile>\n";
    const char *path = test_write_file("pieces.vtp", text, 0);
    fin_mesh *m = NULL;
    fin_log_capture(1);
    int status = fin_vtp_read(path, &m);
    fin_log_capture(0);
    TEST_CHECK(status == FIN_OK, "%s", fin_last_error());
    TEST_CHECK(m->n_points == 7 && m->n_cells == 2, "%zu points %zu cells", m->n_points, m->n_cells);
    const int64_t *q = fin_mesh_cell_points(m, 1);
    TEST_CHECK(q[0] == 3 && q[3] == 6, "second piece's indices offset by 3");
    const fin_array *ab = fin_mesh_point_array(m, "a&b");
    TEST_CHECK(ab && ab->reals[2] == 3 && ab->reals[6] == 7, "entity decoded, comment and "
               "InformationKey skipped, pieces joined");
    TEST_CHECK(fin_mesh_point_array(m, "only here") == NULL, "array of one piece dropped");
    const fin_array *id = fin_mesh_cell_array(m, "id");
    /* piece 2 cells: line (8), polygon (9) */
    TEST_CHECK(id && id->ints[0] == 7 && id->ints[1] == 9, "cell data skip the line cell");
    fin_mesh_destroy(&m);
}

static void test_base64(void)
{
    char text[64];
    unsigned char out[16];
    size_t got;
    TEST_CHECK(fin_base64_encode((const unsigned char *)"Man", 3, text) == 4 &&
                   strcmp(text, "TWFu") == 0, "encode Man: %s", text);
    fin_base64_encode((const unsigned char *)"M", 1, text);
    TEST_CHECK(strcmp(text, "TQ==") == 0, "padding: %s", text);
    fin_base64_stream s;
    /* two padded runs back to back (VTK's header + data) and whitespace */
    fin_base64_stream_init(&s, "TQ==\n  TWE=TWFu", 15);
    TEST_CHECK(fin_base64_read(&s, out, 16, &got) == 0 && got == 6 && memcmp(out, "MMaMan", 6) == 0,
               "concatenated runs: %zu bytes", got);
    fin_base64_stream_init(&s, "TW*u", 4);
    TEST_CHECK(fin_base64_read(&s, out, 3, &got) == -1 && s.pos == 2, "bad character at 2");
    fin_base64_stream_init(&s, "TWE", 3);
    TEST_CHECK(fin_base64_read(&s, out, 3, &got) == 0 && got == 2, "unpadded end");
}

/* A VTP document with the given <VTKFile> attributes and one piece body. */
static const char *vtp_text(const char *root_attrs, const char *piece_attrs, const char *body)
{
    static char text[8192];
    snprintf(text, sizeof text,
             "<VTKFile type=\"PolyData\" %s>\n<PolyData>\n<Piece %s>\n%s\n</Piece>\n</PolyData>\n"
             "</VTKFile>\n",
             root_attrs, piece_attrs, body);
    return text;
}

#define POLYS_OK \
    "<Polys><DataArray type=\"Int32\" Name=\"connectivity\" format=\"ascii\">0 1 2</DataArray>" \
    "<DataArray type=\"Int32\" Name=\"offsets\" format=\"ascii\">3</DataArray></Polys>"
#define POINTS_OK \
    "<Points><DataArray type=\"Float32\" NumberOfComponents=\"3\" format=\"ascii\">" \
    "0 0 0 1 0 0 0 1 0</DataArray></Points>\n"

/* Binary Points content: UInt32 header words then bytes, all base64. */
static const char *binary_points(const uint32_t *words, size_t n_words, const unsigned char *bytes,
                                 size_t n_bytes)
{
    static char text[4096];
    unsigned char raw[1024];
    memcpy(raw, words, 4 * n_words); /* little-endian host */
    memcpy(raw + 4 * n_words, bytes, n_bytes);
    char encoded[2048];
    fin_base64_encode(raw, 4 * n_words + n_bytes, encoded);
    snprintf(text, sizeof text,
             "<Points><DataArray type=\"Float32\" NumberOfComponents=\"3\" format=\"binary\">%s"
             "</DataArray></Points>\n" POLYS_OK,
             encoded);
    return text;
}

struct bad_case {
    char name[64];
    char *text;
    size_t length;
    int status;
    const char *place;
};

static void check_bad(const struct bad_case *c)
{
    TEST_READ_FAILS(fin_vtp_read, c->name, c->text, c->length, c->status, c->place);
}

static char *dup(const char *text)
{
    return fin_strdup(text);
}

static void test_vtp_malformed(void)
{
    const char *piece3 = "NumberOfPoints=\"3\" NumberOfPolys=\"1\"";
    const unsigned char garbage[10] = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10};
    const uint32_t zlib_bad[] = {1, 36, 36, 10}, zlib_ratio[] = {1, 100000000, 100000000, 10},
                   zlib_blocks[] = {4000000000u, 36, 36}, too_long[] = {1000000},
                   short_data[] = {36};
    struct bad_case cases[32];
    size_t n = 0;
#define ADD(NAME, TEXT, STATUS, PLACE)                                                     \
    do {                                                                                   \
        snprintf(cases[n].name, sizeof cases[n].name, "%s", NAME);                         \
        cases[n].text = dup(TEXT);                                                         \
        cases[n].length = 0;                                                               \
        cases[n].status = STATUS;                                                          \
        cases[n].place = PLACE;                                                            \
        n++;                                                                               \
    } while (0)
    ADD("nan.vtp",
        vtp_text("", piece3,
                 "<Points><DataArray type=\"Float64\" Name=\"P\" NumberOfComponents=\"3\" "
                 "format=\"ascii\">0 0 0 1 nan 0 0 1 0</DataArray></Points>" POLYS_OK),
        FIN_ERR_INPUT, "line 4: DataArray 'P': point 1 is not finite");
    ADD("count.vtp",
        vtp_text("", piece3,
                 "<Points><DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">"
                 "0 0 0 1 0 0</DataArray></Points>" POLYS_OK),
        FIN_ERR_FORMAT, "6 values, expected 9");
    ADD("huge.vtp",
        vtp_text("", "NumberOfPoints=\"999999999999999\"", POINTS_OK), FIN_ERR_FORMAT,
        "more than a");
    ADD("index.vtp",
        vtp_text("", piece3,
                 POINTS_OK "<Polys><DataArray type=\"Int32\" Name=\"connectivity\" format=\"ascii\">"
                           "0 1 5</DataArray><DataArray type=\"Int32\" Name=\"offsets\" "
                           "format=\"ascii\">3</DataArray></Polys>"),
        FIN_ERR_INPUT, "<Polys> connectivity value 2: point index 5 out of range [0, 3)");
    ADD("offsets.vtp",
        vtp_text("", "NumberOfPoints=\"3\" NumberOfPolys=\"2\"",
                 POINTS_OK "<Polys><DataArray type=\"Int32\" Name=\"connectivity\" format=\"ascii\">"
                           "0 1 2</DataArray><DataArray type=\"Int32\" Name=\"offsets\" "
                           "format=\"ascii\">3 2</DataArray></Polys>"),
        FIN_ERR_FORMAT, "DataArray 'offsets': value 1 (2) is not a valid end offset");
    ADD("no_polys.vtp", vtp_text("", piece3, POINTS_OK), FIN_ERR_FORMAT,
        "NumberOfPolys=1 but no <Polys>");
    ADD("grid.vtp", "<VTKFile type=\"UnstructuredGrid\"><UnstructuredGrid/></VTKFile>",
        FIN_ERR_FORMAT, "line 1: VTKFile type 'UnstructuredGrid' is not PolyData");
    ADD("tags.vtp", "<VTKFile type=\"PolyData\">\n<PolyData>\n<Piece>\n</Points>\n</VTKFile>",
        FIN_ERR_FORMAT, "line 4: end tag </Points> does not close <Piece> (line 3)");
    ADD("open.vtp", "<VTKFile type=\"PolyData\">\n<PolyData>\n", FIN_ERR_FORMAT,
        "line 2: end of file: <PolyData> is not closed");
    ADD("lz4.vtp", vtp_text("compressor=\"vtkLZ4DataCompressor\"", piece3, POINTS_OK POLYS_OK),
        FIN_ERR_FORMAT, "compressor 'vtkLZ4DataCompressor' is not supported");
    ADD("type.vtp",
        vtp_text("", piece3,
                 "<Points><DataArray type=\"Float16\" NumberOfComponents=\"3\" format=\"ascii\">"
                 "0 0 0 1 0 0 0 1 0</DataArray></Points>" POLYS_OK),
        FIN_ERR_FORMAT, "unknown type 'Float16'");
    ADD("base64.vtp",
        vtp_text("", piece3,
                 "<Points><DataArray type=\"Float32\" Name=\"P\" NumberOfComponents=\"3\" "
                 "format=\"binary\">\n  JAAAAA*=</DataArray></Points>" POLYS_OK),
        FIN_ERR_FORMAT, "DataArray 'P': header: bad base64 character '*' at line 5");
    ADD("zlib.vtp",
        vtp_text("compressor=\"vtkZLibDataCompressor\"", piece3,
                 binary_points(zlib_bad, 4, garbage, 10)),
        FIN_ERR_FORMAT, "block 0: zlib: ");
    ADD("ratio.vtp",
        vtp_text("compressor=\"vtkZLibDataCompressor\"", piece3,
                 binary_points(zlib_ratio, 4, garbage, 10)),
        FIN_ERR_FORMAT, "impossible for zlib");
    ADD("blocks.vtp",
        vtp_text("compressor=\"vtkZLibDataCompressor\"", piece3,
                 binary_points(zlib_blocks, 3, garbage, 10)),
        FIN_ERR_FORMAT, "says 4000000000 blocks");
    ADD("too_long.vtp", vtp_text("", piece3, binary_points(too_long, 1, garbage, 10)),
        FIN_ERR_FORMAT, "header says 1000000 bytes but only");
    ADD("short.vtp", vtp_text("", piece3, binary_points(short_data, 1, garbage, 10)),
        FIN_ERR_FORMAT, "header says 36 bytes but only");
    ADD("appended_none.vtp",
        vtp_text("", piece3,
                 "<Points><DataArray type=\"Float32\" NumberOfComponents=\"3\" format=\"appended\" "
                 "offset=\"0\"/></Points>" POLYS_OK),
        FIN_ERR_FORMAT, "format appended but no <AppendedData>");
    ADD("appended_offset.vtp",
        "<VTKFile type=\"PolyData\"><PolyData><Piece NumberOfPoints=\"1\">"
        "<Points><DataArray type=\"Float32\" NumberOfComponents=\"3\" format=\"appended\" "
        "offset=\"99\"/></Points></Piece></PolyData>"
        "<AppendedData encoding=\"raw\">_abc</AppendedData></VTKFile>",
        FIN_ERR_FORMAT, "bad or missing offset '99'");
    ADD("appended_short.vtp",
        "<VTKFile type=\"PolyData\"><PolyData><Piece NumberOfPoints=\"1\">"
        "<Points><DataArray type=\"Float32\" NumberOfComponents=\"3\" format=\"appended\" "
        "offset=\"0\"/></Points></Piece></PolyData>"
        "<AppendedData encoding=\"raw\">_\x01\x01\x01\x01" "abcd</AppendedData></VTKFile>",
        FIN_ERR_FORMAT, "header says 16843009 bytes but only 4");
    ADD("not_xml.vtp", "solid\n", FIN_ERR_FORMAT, "no <VTKFile> element");

    /* a compressed fixture with one byte of the first zlib stream changed */
    char *data = NULL;
    size_t size = 0;
    TEST_OK(fin_file_read_all(FIXTURES "vtk_appended_raw_zlib.vtp", &data, &size));
    char *underscore = strstr(data, "<AppendedData encoding=\"raw\">");
    TEST_CHECK(underscore != NULL, "fixture has raw appended data");
    underscore = strchr(underscore, '_');
    uint32_t blocks;
    memcpy(&blocks, underscore + 1, 4);
    underscore[1 + 4 * (3 + blocks) + 1] ^= 0x5a; /* second byte of the zlib stream header */
    snprintf(cases[n].name, sizeof cases[n].name, "corrupt_zlib.vtp");
    cases[n].text = data;
    cases[n].length = size;
    cases[n].status = FIN_ERR_FORMAT;
    cases[n].place = "block 0: zlib: ";
    n++;
    /* a fixture cut in the middle of its appended data */
    TEST_OK(fin_file_read_all(FIXTURES "vtk_appended_raw.vtp", &data, &size));
    snprintf(cases[n].name, sizeof cases[n].name, "cut_raw.vtp");
    cases[n].text = data;
    cases[n].length = size - 300;
    cases[n].status = FIN_ERR_FORMAT;
    cases[n].place = "DataArray 'Points': header says 168 bytes but only 50 are left";
    n++;
    /* the same, cut before the XML ends */
    TEST_OK(fin_file_read_all(FIXTURES "vtk_ascii.vtp", &data, &size));
    snprintf(cases[n].name, sizeof cases[n].name, "cut_ascii.vtp");
    cases[n].text = data;
    cases[n].length = size / 2;
    cases[n].status = FIN_ERR_FORMAT;
    cases[n].place = "is not closed";
    n++;

    fin_log_capture(1);
    for (size_t i = 0; i < n && !test_failed(); i++)
        check_bad(&cases[i]);
    fin_log_capture(0);
    for (size_t i = 0; i < n; i++)
        fin_free(cases[i].text);
#undef ADD
}

/* One try of the torture: read, then free what was read. */
static int read_and_free(void *path)
{
    fin_mesh *m = NULL;
    int status = fin_vtp_read(path, &m);
    fin_mesh_destroy(&m);
    return status;
}

static void test_vtp_allocation_torture(void)
{
    const char *files[] = {FIXTURES "vtk_appended_base64_zlib_bigendian.vtp",
                           FIXTURES "vtk_ascii.vtp", FIXTURES "vtk_strips_binary.vtp"};
    for (size_t f = 0; f < sizeof files / sizeof files[0]; f++)
        TEST_ALLOC_TORTURE(files[f], 400, read_and_free, (void *)files[f]);
}

TEST_MAIN(TEST(test_vtp_fixtures), TEST(test_vtp_pieces), TEST(test_base64),
          TEST(test_vtp_malformed), TEST(test_vtp_allocation_torture))
