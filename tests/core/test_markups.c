/* test_markups.c: Slicer Markups JSON reader and writer.
 *
 * Hand-written fixtures for each markup type, frame and unit; a malformed set
 * (each gives a clear error naming the file and, where there is one, the
 * control point); a write/read round trip; the real markups of the Texas
 * TriValve data (skipped when ../shared/data is absent).
 */
#include "fileio.h"
#include "log.h"
#include "markups.h"
#include "test.h"

#include <jansson.h>
#include <math.h>
#include <string.h>

#define SCHEMA "\"@schema\": \"https://raw.githubusercontent.com/slicer/slicer/master/Modules/Loadable/Markups/Resources/Schema/markups-schema-v1.0.3.json#\""

static void test_markups_closed_curve_lps(void)
{
    const char *dir = test_tmp_dir();
    /* Slicer writes exact zeros as the integer 0 */
    const char *path = test_write_file_in(dir, "ring.mrk.json",
        "{" SCHEMA ", \"markups\": [{\"type\": \"ClosedCurve\", \"name\": \"ring\",\n"
        "  \"coordinateSystem\": \"LPS\", \"coordinateUnits\": \"mm\",\n"
        "  \"controlPoints\": [\n"
        "   {\"id\": \"1\", \"label\": \"R-1\", \"position\": [1.5, 0, -2.25], \"positionStatus\": \"defined\"},\n"
        "   {\"id\": \"2\", \"label\": \"R-2\", \"position\": [0, 1, 0], \"positionStatus\": \"defined\"},\n"
        "   {\"id\": \"3\", \"label\": \"R-3\", \"position\": [-1, 0, 1e-3], \"positionStatus\": \"defined\"},\n"
        "   {\"id\": \"4\", \"label\": \"R-4\", \"position\": [0, -1.0, 0], \"positionStatus\": \"defined\"}]}]}\n", 0);
    fin_markup *m = NULL;
    TEST_OK(fin_markup_read(path, 0, &m));
    TEST_CHECK(m->type == FIN_MARKUP_CLOSED_CURVE, "type %d", (int)m->type);
    TEST_CHECK(strcmp(m->name, "ring") == 0, "name %s", m->name);
    TEST_CHECK(m->n_points == 4, "%zu points", m->n_points);
    const double expected[12] = {1.5, 0, -2.25, 0, 1, 0, -1, 0, 1e-3, 0, -1, 0};
    for (int k = 0; k < 12; k++)
        TEST_CHECK(m->points[k] == expected[k], "coordinate %d: %g, expected %g (exact: parsed decimal)",
                   k, m->points[k], expected[k]);
    TEST_CHECK(strcmp(m->labels[3], "R-4") == 0, "label %s", m->labels[3]);
    TEST_CHECK(strcmp(m->input_space, "LPS") == 0, "space %s", m->input_space);
    fin_markup_destroy(&m);
    fin_markup_destroy(&m);
}

static void test_markups_curve_ras(void)
{
    const char *dir = test_tmp_dir();
    const char *path = test_write_file_in(dir, "curve.mrk.json",
        "{\"markups\": [{\"type\": \"Curve\", \"coordinateSystem\": \"RAS\",\n"
        "  \"controlPoints\": [\n"
        "   {\"position\": [1, 2, 3]}, {\"position\": [-4.5, 5, 6]}, {\"position\": [7, -8, 9.25]}]}]}\n", 0);
    fin_markup *m = NULL;
    TEST_OK(fin_markup_read(path, 0, &m));
    TEST_CHECK(m->type == FIN_MARKUP_CURVE, "type");
    TEST_CHECK(strcmp(m->input_space, "RAS") == 0, "RAS recorded");
    TEST_CHECK(strcmp(m->name, "") == 0 && strcmp(m->labels[0], "") == 0, "absent name and label are empty");
    /* RAS -> LPS: x and y negated, z kept; no positionStatus counts as defined (older Slicer files) */
    const double expected[9] = {-1, -2, 3, 4.5, -5, 6, -7, 8, 9.25};
    for (int k = 0; k < 9; k++)
        TEST_CHECK(m->points[k] == expected[k], "coordinate %d: %g, expected %g", k, m->points[k], expected[k]);
    fin_markup_destroy(&m);
}

static void test_markups_point_list_um_skipped(void)
{
    const char *dir = test_tmp_dir();
    const char *path = test_write_file_in(dir, "points.mrk.json",
        "{\"markups\": [\n"
        " {\"type\": \"Fiducial\", \"name\": \"first\", \"controlPoints\": [{\"position\": [1, 1, 1]}]},\n"
        " {\"type\": \"PointList\", \"name\": \"second\", \"coordinateUnits\": \"um\",\n"
        "  \"controlPoints\": [\n"
        "   {\"label\": \"a\", \"position\": [1000, -2500, 0], \"positionStatus\": \"defined\"},\n"
        "   {\"label\": \"b\", \"position\": [1, 2, 3], \"positionStatus\": \"undefined\"},\n"
        "   {\"label\": \"c\", \"positionStatus\": \"preview\"},\n"
        "   {\"label\": \"d\", \"position\": [0, 0, 500], \"positionStatus\": \"defined\"}]}]}\n", 0);
    fin_markup *m = NULL;
    TEST_OK(fin_markup_read(path, 1, &m));
    TEST_CHECK(m->type == FIN_MARKUP_POINT_LIST && strcmp(m->name, "second") == 0, "second markup");
    TEST_CHECK(m->n_points == 2, "undefined and preview points skipped: %zu", m->n_points);
    TEST_CHECK(strcmp(m->labels[0], "a") == 0 && strcmp(m->labels[1], "d") == 0, "labels of defined points");
    /* um -> mm: 1e-3; 1000 um is 1 mm up to one rounding of the product */
    TEST_CLOSE(m->points[0], 1.0, 0, 1e-15, "one multiplication by 1e-3");
    TEST_CLOSE(m->points[1], -2.5, 0, 1e-15, "one multiplication by 1e-3");
    TEST_CLOSE(m->points[5], 0.5, 0, 1e-15, "one multiplication by 1e-3");
    fin_markup_destroy(&m);
    TEST_OK(fin_markup_read(path, 0, &m));
    TEST_CHECK(strcmp(m->name, "first") == 0 && m->n_points == 1, "markup 0");
    fin_markup_destroy(&m);
}

struct bad_case {
    const char *name;
    const char *text;
    int status;
    const char *needle; /* must appear in the message (besides the file name) */
};

static const struct bad_case bad_cases[] = {
    {"truncated", "{\"markups\": [{\"type\": \"Curve\",\n \"controlPoints\": [\n {\"position\": [1, 2",
     FIN_ERR_FORMAT, "line 3"},
    {"nan", "{\"markups\": [{\"type\": \"Fiducial\",\n\"controlPoints\": [\n{\"position\": [NaN, 0, 0]}]}]}",
     FIN_ERR_FORMAT, "line 3"},
    {"overflow", "{\"markups\": [{\"type\": \"Fiducial\", \"controlPoints\": [{\"position\": [1e999, 0, 0]}]}]}",
     FIN_ERR_FORMAT, "line 1"},
    {"not_object", "[1, 2, 3]", FIN_ERR_FORMAT, "top level"},
    {"no_markups", "{\"points\": []}", FIN_ERR_FORMAT, "missing \"markups\""},
    {"markups_object", "{\"markups\": {\"type\": \"Curve\"}}", FIN_ERR_FORMAT, "\"markups\" must be an array"},
    {"empty_markups", "{\"markups\": []}", FIN_ERR_INPUT, "no markup 0"},
    {"markup_number", "{\"markups\": [3]}", FIN_ERR_FORMAT, "markup 0: not a JSON object"},
    {"no_type", "{\"markups\": [{\"controlPoints\": []}]}", FIN_ERR_FORMAT, "missing \"type\""},
    {"type_number", "{\"markups\": [{\"type\": 5, \"controlPoints\": []}]}", FIN_ERR_FORMAT,
     "\"type\" must be a string"},
    {"type_line", "{\"markups\": [{\"type\": \"Line\", \"controlPoints\": []}]}", FIN_ERR_FORMAT,
     "type \"Line\" is not supported"},
    {"system", "{\"markups\": [{\"type\": \"Curve\", \"coordinateSystem\": \"XYZ\", \"controlPoints\": []}]}",
     FIN_ERR_FORMAT, "coordinateSystem \"XYZ\""},
    {"system_type", "{\"markups\": [{\"type\": \"Curve\", \"coordinateSystem\": 0, \"controlPoints\": []}]}",
     FIN_ERR_FORMAT, "\"coordinateSystem\" must be a string"},
    {"units", "{\"markups\": [{\"type\": \"Curve\", \"coordinateUnits\": \"cm\", \"controlPoints\": []}]}",
     FIN_ERR_FORMAT, "coordinateUnits \"cm\""},
    {"no_points", "{\"markups\": [{\"type\": \"Curve\"}]}", FIN_ERR_FORMAT, "missing \"controlPoints\""},
    {"points_object", "{\"markups\": [{\"type\": \"Curve\", \"controlPoints\": {}}]}", FIN_ERR_FORMAT,
     "\"controlPoints\" must be an array"},
    {"point_number", "{\"markups\": [{\"type\": \"Fiducial\", \"controlPoints\": [{\"position\": [0,0,0]}, 7]}]}",
     FIN_ERR_FORMAT, "control point 2: not a JSON object"},
    {"position_string", "{\"markups\": [{\"type\": \"Fiducial\", \"controlPoints\": [{\"label\": \"F-1\", "
     "\"position\": \"1 2 3\"}]}]}", FIN_ERR_FORMAT, "control point 1 (\"F-1\")"},
    {"position_short", "{\"markups\": [{\"type\": \"Fiducial\", \"controlPoints\": [{\"position\": [0,0,0]}, "
     "{\"position\": [1, 2]}]}]}", FIN_ERR_FORMAT, "control point 2: \"position\" must be an array of 3"},
    {"position_long", "{\"markups\": [{\"type\": \"Fiducial\", \"controlPoints\": [{\"position\": [1, 2, 3, 4]}]}]}",
     FIN_ERR_FORMAT, "array of 3 numbers"},
    {"position_bool", "{\"markups\": [{\"type\": \"Fiducial\", \"controlPoints\": [{\"position\": [1, true, 3]}]}]}",
     FIN_ERR_FORMAT, "array of 3 numbers"},
    {"no_position", "{\"markups\": [{\"type\": \"Fiducial\", \"controlPoints\": [{\"positionStatus\": \"defined\"}]}]}",
     FIN_ERR_FORMAT, "control point 1: missing \"position\""},
    {"status_type", "{\"markups\": [{\"type\": \"Fiducial\", \"controlPoints\": [{\"position\": [0,0,0], "
     "\"positionStatus\": 1}]}]}", FIN_ERR_FORMAT, "\"positionStatus\" must be a string"},
    {"label_type", "{\"markups\": [{\"type\": \"Fiducial\", \"controlPoints\": [{\"position\": [0,0,0], "
     "\"label\": 1}]}]}", FIN_ERR_FORMAT, "control point 1: \"label\" must be a string"},
    {"two_points", "{\"markups\": [{\"type\": \"ClosedCurve\", \"name\": \"ring\", \"controlPoints\": [\n"
     "{\"position\": [0,0,0]}, {\"position\": [1,0,0]}, {\"position\": [0,1,0], \"positionStatus\": \"undefined\"}]}]}",
     FIN_ERR_INPUT, "2 defined control points"},
    {"duplicate_key", "{\"markups\": [{\"type\": \"Curve\", \"type\": \"Fiducial\", \"controlPoints\": []}]}",
     FIN_ERR_FORMAT, "duplicate"},
};

static void test_markups_malformed(void)
{
    const char *dir = test_tmp_dir();
    long before = fin_alloc_live_blocks();
    fin_log_capture(1);
    for (size_t i = 0; i < sizeof bad_cases / sizeof bad_cases[0]; i++) {
        const struct bad_case *c = &bad_cases[i];
        char name[64];
        snprintf(name, sizeof name, "%s.mrk.json", c->name);
        const char *path = test_write_file_in(dir, name, c->text, 0);
        fin_markup *m = NULL;
        fin_clear_error();
        int status = fin_markup_read(path, 0, &m);
        TEST_CHECK(status == c->status && m == NULL, "%s: status %d (expected %d): %s", c->name, status,
                   c->status, fin_last_error());
        TEST_CHECK(strstr(fin_last_error(), path) != NULL, "%s: message names the file: %s", c->name,
                   fin_last_error());
        TEST_CHECK(strstr(fin_last_error(), c->needle) != NULL, "%s: message should say \"%s\": %s",
                   c->name, c->needle, fin_last_error());
        TEST_CHECK(fin_alloc_live_blocks() == before, "%s: leak", c->name);
    }
    char path[1200];
    snprintf(path, sizeof path, "%s/absent.mrk.json", dir);
    fin_markup *m = NULL;
    TEST_CHECK(fin_markup_read(path, 0, &m) == FIN_ERR_IO, "missing file");
    TEST_CHECK(strstr(fin_last_error(), path), "names the file: %s", fin_last_error());
    fin_log_capture(0);
}

static void test_markups_write_round_trip(void)
{
    char dir[1100], path[1200];
    snprintf(dir, sizeof dir, "%s", test_tmp_dir());
    snprintf(path, sizeof path, "%s/out.mrk.json", dir);
    const double xyz[12] = {0.1, -0.2, 1.0 / 3.0, 1e-17, 12345.678901234567, -0.0,
                            2.0, 0.0, -7.5, 3.141592653589793, 2.718281828459045, 1e10};
    const char *labels[4] = {"A-1", "A-2", NULL, "A-4"};
    fin_markup *m = NULL, *back = NULL;
    TEST_OK(fin_markup_create(FIN_MARKUP_CLOSED_CURVE, "annulus", 4, xyz, labels, &m));
    TEST_OK(fin_markup_write(m, path));
    TEST_OK(fin_markup_read(path, 0, &back));
    TEST_CHECK(back->type == FIN_MARKUP_CLOSED_CURVE && back->n_points == 4, "type and count");
    /* 17 significant digits: the doubles come back bit for bit */
    for (int k = 0; k < 12; k++)
        TEST_CHECK(back->points[k] == xyz[k], "coordinate %d: %.17g, expected %.17g", k, back->points[k], xyz[k]);
    TEST_CHECK(strcmp(back->labels[0], "A-1") == 0 && strcmp(back->labels[2], "") == 0, "labels");
    TEST_CHECK(strcmp(back->name, "annulus") == 0, "name");
    /* the fields Slicer needs, checked on the raw JSON */
    json_error_t error;
    json_t *root = json_load_file(path, 0, &error);
    TEST_CHECK(root, "written file parses: %s", error.text);
    const char *schema = NULL, *type = NULL, *system = NULL, *status = NULL, *id = NULL;
    int ok = json_unpack(root, "{s:s, s:[{s:s, s:s, s:[{s:s, s:s}, *]}]}", "@schema", &schema, "markups", "type",
                         &type, "coordinateSystem", &system, "controlPoints", "id", &id, "positionStatus",
                         &status) == 0;
    TEST_CHECK(ok, "schema, type, coordinateSystem, controlPoints[0].id/positionStatus present");
    TEST_CHECK(strstr(schema, "markups-schema-v1.0") && strcmp(type, "ClosedCurve") == 0 &&
               strcmp(system, "LPS") == 0 && strcmp(status, "defined") == 0 && strcmp(id, "1") == 0,
               "values: %s %s %s %s %s", schema, type, system, status, id);
    json_decref(root);
    fin_markup_destroy(&back);
    fin_markup_destroy(&m);
    /* point lists are written as "Fiducial"; a curve of 2 points and a NaN are refused, nothing written */
    TEST_OK(fin_markup_create(FIN_MARKUP_POINT_LIST, "p", 1, xyz, NULL, &m));
    TEST_OK(fin_markup_write(m, path));
    TEST_OK(fin_markup_read(path, 0, &back));
    TEST_CHECK(back->type == FIN_MARKUP_POINT_LIST && back->n_points == 1, "point list");
    fin_markup_destroy(&back);
    fin_markup_destroy(&m);
    remove(path);
    fin_log_capture(1);
    TEST_OK(fin_markup_create(FIN_MARKUP_CURVE, "c", 2, xyz, NULL, &m));
    TEST_CHECK(fin_markup_write(m, path) == FIN_ERR_INPUT, "curve of 2 points refused");
    fin_markup_destroy(&m);
    double bad[9] = {0, 0, 0, 1, NAN, 0, 0, 1, 0};
    TEST_OK(fin_markup_create(FIN_MARKUP_CURVE, "c", 3, bad, NULL, &m));
    TEST_CHECK(fin_markup_write(m, path) == FIN_ERR_INPUT, "NaN refused");
    TEST_CHECK(strstr(fin_last_error(), "control point 2"), "names the point: %s", fin_last_error());
    fin_markup_destroy(&m);
    TEST_OK(fin_markup_create(FIN_MARKUP_CURVE, "c", 3, xyz, NULL, &m));
    snprintf(path, sizeof path, "%s/no/dir/out.mrk.json", dir);
    TEST_CHECK(fin_markup_write(m, path) == FIN_ERR_IO, "missing folder");
    fin_markup_destroy(&m);
    fin_log_capture(0);
    TEST_CHECK(test_count_entries(dir) == 0, "no file or temporary left");
}

/* One try of the torture: read, then free what was read. */
static int read_and_free(void *path)
{
    fin_markup *m = NULL;
    int status = fin_markup_read(path, 0, &m);
    fin_markup_destroy(&m);
    return status;
}

static void test_markups_allocation_torture(void)
{
    const char *dir = test_tmp_dir();
    const char *path = test_write_file_in(dir, "t.mrk.json",
        "{\"markups\": [{\"type\": \"Curve\", \"name\": \"n\", \"controlPoints\": [\n"
        "{\"label\": \"a\", \"position\": [0, 0, 0]}, {\"label\": \"b\", \"position\": [1, 0, 0]},\n"
        "{\"label\": \"c\", \"position\": [0, 1, 0]}]}]}", 0);
    TEST_ALLOC_TORTURE(path, 100, read_and_free, (void *)path);
}

/* The real markups of the Texas TriValve data set (README of the data gives the counts). */
static void test_markups_texas_trivalve(void)
{
    struct {
        const char *file;
        enum fin_markup_type type;
        size_t count;
    } expected[] = {
        {"annulus_diastole.mrk.json", FIN_MARKUP_CLOSED_CURVE, 48},
        {"annulus_systole.mrk.json", FIN_MARKUP_CLOSED_CURVE, 48},
        {"free_edge_diastole.mrk.json", FIN_MARKUP_CLOSED_CURVE, 60},
        {"commissures.mrk.json", FIN_MARKUP_POINT_LIST, 3},
        {"commissures_free_edge.mrk.json", FIN_MARKUP_POINT_LIST, 3},
    };
    for (size_t i = 0; i < sizeof expected / sizeof expected[0]; i++) {
        char relative[128];
        snprintf(relative, sizeof relative, "texas-trivalve-1.1/healthy/%s", expected[i].file);
        const char *path = test_shared_data(relative);
        if (!path) {
            test_skip("../shared/data/%s is absent", relative);
            return;
        }
        fin_markup *m = NULL;
        TEST_OK(fin_markup_read(path, 0, &m));
        TEST_CHECK(m->type == expected[i].type && m->n_points == expected[i].count, "%s: type %d, %zu points",
                   expected[i].file, (int)m->type, m->n_points);
        TEST_CHECK(strcmp(m->input_space, "LPS") == 0, "%s declares LPS", expected[i].file);
        if (i == 0) {
            /* first control point as written in the file ("A-1": 14.48482, 8.936468, 1.559238) */
            TEST_CHECK(m->points[0] == 14.48482 && m->points[1] == 8.936468 && m->points[2] == 1.559238,
                       "first annulus point %.17g %.17g %.17g", m->points[0], m->points[1], m->points[2]);
            TEST_CHECK(strcmp(m->labels[0], "A-1") == 0, "label %s", m->labels[0]);
            /* the data README gives the control polygon length, 97.42 mm (rounded to 0.01 mm) */
            double length = 0;
            for (size_t p = 0; p < m->n_points; p++) {
                const double *a = m->points + 3 * p, *b = m->points + 3 * ((p + 1) % m->n_points);
                length += sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                               (a[2] - b[2]) * (a[2] - b[2]));
            }
            TEST_CLOSE(length, 97.42, 0.005, 0, "README value rounded to 0.01 mm");
        }
        fin_markup_destroy(&m);
    }
}

TEST_MAIN(TEST(test_markups_closed_curve_lps), TEST(test_markups_curve_ras),
          TEST(test_markups_point_list_um_skipped), TEST(test_markups_malformed),
          TEST(test_markups_write_round_trip), TEST(test_markups_allocation_torture),
          TEST(test_markups_texas_trivalve))
