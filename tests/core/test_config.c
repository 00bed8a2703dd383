/* test_config.c: reading case files, every error path, overrides, JSON, the schema.
 *
 * Values are checked against the definitions of the units (exact decimal
 * scaling, see test_units.c for the tolerance's reason); messages are checked
 * for the file, the line and the part that tells the user what to do.
 */
#include "config.h"
#include "log.h"
#include "test.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

/* Read @p text expecting failure with @p status; the message must contain every part. */
static int expect_error(const char *text, int status, const char *part1, const char *part2)
{
    const char *path = test_write_file("bad.ini", text, 0);
    fin_config *config = NULL;
    fin_log_capture(1);
    fin_clear_error();
    int got = fin_config_read(path, &config);
    fin_log_capture(0);
    if (got != status || config != NULL) {
        test_fail_at(__FILE__, __LINE__, "status %d (expected %d) for:\n%s\nmessage: %s", got,
                     status, text, fin_last_error());
        fin_config_destroy(&config);
        return 0;
    }
    const char *m = fin_last_error();
    if (!strstr(m, "bad.ini") || (part1 && !strstr(m, part1)) || (part2 && !strstr(m, part2))) {
        test_fail_at(__FILE__, __LINE__, "message '%s' lacks the file, '%s' or '%s'", m,
                     part1 ? part1 : "", part2 ? part2 : "");
        return 0;
    }
    return 1;
}

static void test_config_defaults(void)
{
    fin_config *config = NULL;
    TEST_OK(fin_config_create_default(&config));
    TEST_CLOSE(fin_config_real(config, "loads", "pressure"), 0.0133, 0, 4e-16, "13.3 kPa, paper");
    TEST_CLOSE(fin_config_real(config, "material", "thickness"), 0.39, 0, 4e-16, "0.39 mm, paper");
    TEST_CLOSE(fin_config_real(config, "loads", "ramp_time"), 0.05, 0, 4e-16, "50 ms, paper");
    TEST_CLOSE(fin_config_real(config, "chordae", "force"), 2.0, 0, 4e-16, "2000 mN, paper");
    TEST_CLOSE(fin_config_real(config, "chordae", "stretch_slack"), 1.01, 0, 0, "paper");
    TEST_CLOSE(fin_config_real(config, "chordae", "stretch_taut"), 1.03, 0, 0, "paper");
    TEST_CLOSE(fin_config_real(config, "solver", "dt_max"), 1e-4, 0, 0, "paper");
    TEST_CLOSE(fin_config_real(config, "solver", "dt_min"), 1e-8, 0, 0, "paper");
    TEST_CLOSE(fin_config_real(config, "material", "density"), 1e-9, 0, 4e-16, "1 g/cm^3");
    TEST_CLOSE(fin_config_real(config, "metrics", "within_tolerance"), 0.03, 0, 0, "paper");
    TEST_CHECK(strcmp(fin_config_string(config, "material", "model"), "lee-sacks") == 0, "model");
    TEST_CHECK(strcmp(fin_config_string(config, "case", "name"), "") == 0, "empty name");
    TEST_CHECK(fin_config_has_word(config, "enforce", "omit_regions", "commissure"), "omit");
    TEST_CHECK(!fin_config_has_word(config, "enforce", "omit_regions", "coaptation"), "omit");
    TEST_CHECK(fin_config_bool(config, "enforce", "tension") == 1, "tension flag");
    TEST_CHECK(fin_config_int(config, "material", "thickness_points") == 2, "points");
    TEST_CHECK(!fin_config_is_set(config, "loads", "pressure"), "default is not set");
    TEST_CHECK(strcmp(fin_config_path(config), "") == 0, "no path");
    size_t n = 99;
    fin_config_real_list(config, "render", "range", &n);
    TEST_CHECK(n == 0, "empty list");
    fin_config_destroy(&config);
    fin_config_destroy(&config);
    TEST_CHECK(config == NULL, "destroy sets NULL");
}

/* Every schema entry is well formed: known type, choices where needed, a default
 * that is one of the choices, a meaning, no duplicate, and a parsable range. */
static void test_config_schema_well_formed(void)
{
    for (size_t i = 0; fin_config_schema[i].section; i++) {
        const fin_config_key *k = &fin_config_schema[i];
        TEST_CHECK(k->key && k->key[0] && k->meaning && k->meaning[0], "entry %zu", i);
        TEST_CHECK(strlen(k->section) + strlen(k->key) < 60, "[%s] %s: name too long", k->section,
                   k->key);
        TEST_CHECK((k->type != FIN_KEY_CHOICE && k->type != FIN_KEY_CHOICE_LIST) ||
                       (k->choices && k->choices[0]),
                   "[%s] %s: choices", k->section, k->key);
        TEST_CHECK(k->type == FIN_KEY_REAL || k->type == FIN_KEY_REAL_LIST ||
                       k->dimension == FIN_DIM_NONE,
                   "[%s] %s: only reals have a dimension", k->section, k->key);
        for (size_t j = 0; j < i; j++)
            TEST_CHECK(strcmp(fin_config_schema[j].section, k->section) != 0 ||
                           strcmp(fin_config_schema[j].key, k->key) != 0,
                       "[%s] %s is in the schema twice", k->section, k->key);
        if (k->range) {
            size_t n = strlen(k->range);
            TEST_CHECK((k->range[0] == '(' || k->range[0] == '[') &&
                           (k->range[n - 1] == ')' || k->range[n - 1] == ']') &&
                           strchr(k->range, ','),
                       "[%s] %s: range '%s'", k->section, k->key, k->range);
        }
        TEST_CHECK(fin_config_find_key(k->section, k->key) == k, "find [%s] %s", k->section,
                   k->key);
    }
    TEST_CHECK(fin_config_find_key("solver", "nothing") == NULL, "find unknown");
}

static const char *good_case =
    "; Test case: every kind of value, comments of both kinds\n"
    "# hash comment\n"
    "\n"
    "[case]\n"
    "name = tc1            ; inline semicolon comment\n"
    "kind = tc1 # inline hash comment\n"
    "target = targets/sys#1.vtk\n"
    "mesh = /abs/mesh.vtkhdf\n"
    "   [loads]   \n"
    "  pressure = 100 mmHg\n"
    "cef_force=6.0N\n"
    "annulus_motion = On\n"
    "ramp_time: 50 ms\n"
    "[material]\n"
    "c0 = 200kPa\n"
    "c1 = 2 MPa\n"
    "c2 = 0.5\n"
    "thickness = 390 um\n"
    "density = 1000 kg/m^3\n"
    "thickness_points = 3\n"
    "[solver]\n"
    "max_iterations = 30\n"
    "analysis = static\n"
    "rayleigh_alpha = 10 Hz\n"
    "[enforce]\n"
    "penalty = 5 kPa/mm\n"
    "omit_regions = commissure , coaptation\n"
    "tension = no\n"
    "[render]\n"
    "range = -0.1, 0.3\n"
    "[chordae]\n"
    "force = 2 N\n";

static void test_config_read_values(void)
{
    const char *path = test_write_file("case.ini", good_case, 0);
    fin_config *config = NULL;
    TEST_OK(fin_config_read(path, &config));
    TEST_CHECK(strcmp(fin_config_string(config, "case", "name"), "tc1") == 0, "';' comment cut: '%s'",
               fin_config_string(config, "case", "name"));
    TEST_CHECK(strcmp(fin_config_string(config, "case", "kind"), "tc1") == 0, "'#' comment cut");
    TEST_CHECK(strcmp(fin_config_string(config, "case", "target"), "targets/sys#1.vtk") == 0,
               "'#' inside a word is kept: '%s'", fin_config_string(config, "case", "target"));
    TEST_CLOSE(fin_config_real(config, "loads", "pressure"), 0.0133322387415, 0, 1e-15, "100 mmHg");
    TEST_CLOSE(fin_config_real(config, "loads", "cef_force"), 6.0, 0, 0, "6.0 N");
    TEST_CHECK(fin_config_bool(config, "loads", "annulus_motion") == 1, "On is true");
    TEST_CLOSE(fin_config_real(config, "loads", "ramp_time"), 0.05, 0, 4e-16, "name: value form");
    TEST_CLOSE(fin_config_real(config, "material", "c0"), 0.2, 0, 4e-16, "200 kPa");
    TEST_CLOSE(fin_config_real(config, "material", "thickness"), 0.39, 0, 4e-16, "390 um");
    TEST_CLOSE(fin_config_real(config, "material", "density"), 1e-9, 0, 4e-16, "1000 kg/m^3");
    TEST_CHECK(fin_config_int(config, "material", "thickness_points") == 3, "int");
    TEST_CHECK(fin_config_int(config, "solver", "max_iterations") == 30, "int");
    TEST_CHECK(fin_config_has_word(config, "solver", "analysis", "static"), "choice");
    TEST_CLOSE(fin_config_real(config, "solver", "rayleigh_alpha"), 10.0, 0, 0, "10 Hz");
    TEST_CLOSE(fin_config_real(config, "enforce", "penalty"), 0.005, 0, 4e-16, "5 kPa/mm");
    TEST_CHECK(fin_config_has_word(config, "enforce", "omit_regions", "coaptation") &&
                   fin_config_has_word(config, "enforce", "omit_regions", "commissure") &&
                   !fin_config_has_word(config, "enforce", "omit_regions", "belly"),
               "word list");
    TEST_CHECK(strcmp(fin_config_string(config, "enforce", "omit_regions"),
                      "commissure,coaptation") == 0,
               "list text normalized: '%s'", fin_config_string(config, "enforce", "omit_regions"));
    TEST_CHECK(fin_config_bool(config, "enforce", "tension") == 0, "no is false");
    size_t n = 0;
    const double *range = fin_config_real_list(config, "render", "range", &n);
    TEST_CHECK(n == 2 && range[0] == -0.1 && range[1] == 0.3, "real list (%zu)", n);
    TEST_CHECK(fin_config_is_set(config, "loads", "pressure"), "set from the file");
    TEST_CHECK(!fin_config_is_set(config, "loads", "pressure_face"), "default");
    TEST_CHECK(strcmp(fin_config_path(config), path) == 0, "path");
    /* File names resolve against the case folder; absolute ones stay. */
    char *file = NULL, expected[1100];
    TEST_OK(fin_config_file(config, "case", "target", &file));
    snprintf(expected, sizeof expected, "%.*s/targets/sys#1.vtk",
             (int)(strrchr(path, '/') - path), path);
    TEST_CHECK(file && strcmp(file, expected) == 0, "resolved '%s'", file ? file : "(null)");
    fin_free(file);
    TEST_OK(fin_config_file(config, "case", "mesh", &file));
    TEST_CHECK(file && strcmp(file, "/abs/mesh.vtkhdf") == 0, "absolute stays");
    fin_free(file);
    TEST_OK(fin_config_file(config, "case", "medial_surface", &file));
    TEST_CHECK(file == NULL, "empty name gives NULL");
    fin_config_destroy(&config);
}

static void test_config_crlf_bom_and_blank_value(void)
{
    const char *path = test_write_file("crlf.ini", "\xef\xbb\xbf[loads]\r\npressure = 10 kPa\r\n"
                                              "[case]\r\nname =\r\n", 0);
    fin_config *config = NULL;
    TEST_OK(fin_config_read(path, &config));
    TEST_CLOSE(fin_config_real(config, "loads", "pressure"), 0.01, 0, 4e-16, "CRLF line");
    TEST_CHECK(strcmp(fin_config_string(config, "case", "name"), "") == 0, "blank text value");
    TEST_CHECK(fin_config_is_set(config, "case", "name"), "blank value is still set");
    fin_config_destroy(&config);
    /* An empty file gives the defaults. */
    TEST_OK(fin_config_read(test_write_file("empty.ini", "", 0), &config));
    TEST_CLOSE(fin_config_real(config, "loads", "pressure"), 0.0133, 0, 4e-16, "default");
    fin_config_destroy(&config);
}

static void test_config_errors(void)
{
    /* unknown section and key, with the closest known one */
    if (!expect_error("[solvr]\nmax_iterations = 3\n", FIN_ERR_INPUT, "line 1: unknown section [solvr]",
                      "did you mean [solver]?"))
        return;
    if (!expect_error("[loads]\n[sovler]\n", FIN_ERR_INPUT, "line 2", "did you mean [solver]?"))
        return;
    if (!expect_error("[solver]\nmax_iter = 30\n", FIN_ERR_INPUT,
                      "line 2: unknown key 'max_iter' in [solver]",
                      "did you mean [solver] max_iterations?"))
        return;
    if (!expect_error("[solver]\nmax_iteratoins = 30\n", FIN_ERR_INPUT, "line 2",
                      "did you mean [solver] max_iterations?"))
        return;
    if (!expect_error("[loads]\nthickness = 0.39 mm\n", FIN_ERR_INPUT, "unknown key 'thickness'",
                      "did you mean [material] thickness?"))
        return;
    if (!expect_error("[loads]\nPressure = 1 kPa\n", FIN_ERR_INPUT, "unknown key 'Pressure'",
                      "did you mean [loads] pressure?"))
        return;
    /* units */
    if (!expect_error("[loads]\npressure = 13.3\n", FIN_ERR_INPUT, "line 2: [loads] pressure",
                      "missing unit: expected a stress such as 13.3 kPa"))
        return;
    if (!expect_error("[material]\nthickness = 0.39 kPa\n", FIN_ERR_INPUT,
                      "[material] thickness", "kPa is a stress, expected a length"))
        return;
    if (!expect_error("[material]\nc2 = 0.3 mm\n", FIN_ERR_INPUT, "[material] c2",
                      "takes no unit"))
        return;
    if (!expect_error("[loads]\npressure = 13.3 kpa\n", FIN_ERR_INPUT, "line 2",
                      "did you mean kPa?"))
        return;
    if (!expect_error("[loads]\npressure = 13,3 kPa\n", FIN_ERR_INPUT, "line 2",
                      "the decimal point is '.'"))
        return;
    if (!expect_error("[loads]\npressure = 13.3 kPa extra\n", FIN_ERR_INPUT, "line 2",
                      "trailing text 'extra'"))
        return;
    if (!expect_error("[loads]\npressure = inf kPa\n", FIN_ERR_INPUT, "line 2", "not a number"))
        return;
    if (!expect_error("[loads]\npressure =\n", FIN_ERR_INPUT, "line 2", "missing value"))
        return;
    /* ranges */
    if (!expect_error("[material]\nthickness = -0.39 mm\n", FIN_ERR_INPUT, "[material] thickness",
                      "must be in (0,inf)"))
        return;
    if (!expect_error("[material]\nthickness_points = 0\n", FIN_ERR_INPUT, "thickness_points",
                      "must be in [1,10]"))
        return;
    /* int, bool, choice, lists */
    if (!expect_error("[solver]\nmax_iterations = 3.5\n", FIN_ERR_INPUT, "line 2",
                      "'3.5' is not an integer"))
        return;
    if (!expect_error("[solver]\nmax_iterations = 99999999999999999999999\n", FIN_ERR_INPUT,
                      "line 2", "out of range"))
        return;
    if (!expect_error("[solver]\nline_search = maybe\n", FIN_ERR_INPUT, "line 2",
                      "use true/false, yes/no, on/off or 1/0"))
        return;
    if (!expect_error("[solver]\nanalysis = dynamik\n", FIN_ERR_INPUT,
                      "'dynamik' is not one of static, dynamic", "did you mean dynamic?"))
        return;
    if (!expect_error("[material]\nmodel = abaqus\n", FIN_ERR_INPUT,
                      "not one of lee-sacks, lee-sacks-uncoupled, neo-hookean, svk", NULL))
        return;
    if (!expect_error("[enforce]\nomit_regions = commissure,leaflet\n", FIN_ERR_INPUT,
                      "'leaflet' is not one of commissure, coaptation, belly", NULL))
        return;
    if (!expect_error("[enforce]\nomit_regions = commissure,commissure\n", FIN_ERR_INPUT,
                      "listed twice", NULL))
        return;
    if (!expect_error("[enforce]\nomit_regions = commissure,,belly\n", FIN_ERR_INPUT,
                      "empty item", NULL))
        return;
    if (!expect_error("[render]\nrange = 0, 0.3 mm\n", FIN_ERR_INPUT, "item 2", "takes no unit"))
        return;
    /* structure */
    if (!expect_error("[solver]\nmax_iterations = 3\n\nmax_iterations = 4\n", FIN_ERR_INPUT,
                      "line 4: [solver] max_iterations is given twice", "first on line 2"))
        return;
    if (!expect_error("[solver]\nmax_iterations = 3\n[loads]\n[solver]\nmax_iterations = 4\n",
                      FIN_ERR_INPUT, "line 5", "given twice"))
        return;
    if (!expect_error("pressure = 1 kPa\n", FIN_ERR_FORMAT, "line 1: key 'pressure' before any [section]",
                      NULL))
        return;
    if (!expect_error("[loads]\npressure 13 kPa\n", FIN_ERR_FORMAT, "line 2",
                      "expected '[section]' or 'key = value'"))
        return;
    if (!expect_error("[loads\npressure = 1 kPa\n", FIN_ERR_FORMAT, "line 1", "expected '[section]'"))
        return;
    if (!expect_error("[loads] pressure = 1 kPa\n", FIN_ERR_FORMAT, "line 1",
                      "after the section header [loads]"))
        return;
    if (!expect_error("[loads]\n= 1 kPa\n", FIN_ERR_FORMAT, "line 2", "missing key name"))
        return;
    /* the first of several errors is the one reported */
    if (!expect_error("[loads]\nnonsense\npressure = 1\n", FIN_ERR_FORMAT, "line 2", NULL))
        return;
    if (!expect_error("[loads]\npressure = 1\nnonsense\n", FIN_ERR_INPUT, "line 2", "missing unit"))
        return;
    /* not text */
    const char *path = test_write_file("nul.ini", "[loads]\n", 0);
    FILE *f = fopen(path, "ab");
    TEST_CHECK(f != NULL, "append");
    fputc(0, f);
    fputs("x\n", f);
    fclose(f);
    fin_config *config = NULL;
    fin_log_capture(1);
    TEST_CHECK(fin_config_read(path, &config) == FIN_ERR_FORMAT && !config, "NUL byte refused");
    fin_log_capture(0);
    TEST_CHECK(strstr(fin_last_error(), "not a text file"), "%s", fin_last_error());
}

/* Lines inih would cut: 199 characters pass, 200 are refused with the line number. */
static void test_config_long_lines(void)
{
    char text[1024];
    char name[200];
    memset(name, 'a', sizeof name);
    /* "name = " is 7 characters: a value of 192 makes a 199-character line */
    snprintf(text, sizeof text, "[case]\n; comment\nname = %.*s\n", 192, name);
    fin_config *config = NULL;
    TEST_OK(fin_config_read(test_write_file("long.ini", text, 0), &config));
    TEST_CHECK(strlen(fin_config_string(config, "case", "name")) == 192, "199-character line read whole");
    fin_config_destroy(&config);
    snprintf(text, sizeof text, "[case]\n; comment\nname = %.*s\n", 193, name);
    if (!expect_error(text, FIN_ERR_FORMAT, "line 3 is too long (200 characters)", "at most 199"))
        return;
    /* a long comment counts too (inih would read its tail as a new line) */
    snprintf(text, sizeof text, "[case]\n\n\n;%.*s%.*s\n", 150, name, 150, name);
    if (!expect_error(text, FIN_ERR_FORMAT, "line 4 is too long", NULL))
        return;
    /* CRLF: the '\r' is not counted */
    snprintf(text, sizeof text, "[case]\r\nname = %.*s\r\n", 192, name);
    TEST_OK(fin_config_read(test_write_file("long.ini", text, 0), &config));
    fin_config_destroy(&config);
}

static void test_config_missing_file(void)
{
    fin_config *config = NULL;
    char path[1100];
    snprintf(path, sizeof path, "%s/no-such-case.ini", test_tmp_dir());
    fin_log_capture(1);
    int status = fin_config_read(path, &config);
    fin_log_capture(0);
    TEST_CHECK(status == FIN_ERR_IO && config == NULL, "status %d", status);
    TEST_CHECK(strstr(fin_last_error(), "no-such-case.ini") != NULL, "names the file: %s",
               fin_last_error());
}

static void test_config_set(void)
{
    fin_config *config = NULL;
    TEST_OK(fin_config_create_default(&config));
    TEST_OK(fin_config_set(config, "solver.max_iterations=30"));
    TEST_CHECK(fin_config_int(config, "solver", "max_iterations") == 30, "int set");
    TEST_OK(fin_config_set(config, " loads.pressure = 10 kPa "));
    TEST_CLOSE(fin_config_real(config, "loads", "pressure"), 0.01, 0, 4e-16, "real set");
    TEST_CHECK(fin_config_is_set(config, "loads", "pressure"), "marked set");
    TEST_OK(fin_config_set(config, "loads.pressure=12 kPa")); /* a later one wins */
    TEST_CLOSE(fin_config_real(config, "loads", "pressure"), 0.012, 0, 4e-16, "second set");
    TEST_OK(fin_config_set(config, "enforce.omit_regions="));
    TEST_CHECK(!fin_config_has_word(config, "enforce", "omit_regions", "commissure"), "emptied");
    TEST_OK(fin_config_set(config, "case.name=a=b")); /* only the first '=' splits */
    TEST_CHECK(strcmp(fin_config_string(config, "case", "name"), "a=b") == 0, "value with '='");
    static const struct {
        const char *text, *part;
    } bad[] = {
        {"solver.max_iter=30", "did you mean [solver] max_iterations?"},
        {"solvr.max_iterations=30", "did you mean [solver]?"},
        {"max_iterations=30", "expected section.key=value"},
        {"solver.max_iterations", "expected section.key=value"},
        {"loads.pressure=13.3", "missing unit: expected a stress such as 13.3 kPa"},
        {"loads.pressure=13.3 mm", "mm is a length, expected a stress"},
        {"solver.analysis=quasi", "not one of static, dynamic"},
        {"solver.line_search=perhaps", "true/false"},
        {"solver.max_iterations=lots", "not an integer"},
    };
    fin_log_capture(1);
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        int status = fin_config_set(config, bad[i].text);
        TEST_CHECK(status == FIN_ERR_USAGE, "'%s' accepted (%d)", bad[i].text, status);
        TEST_CHECK(strstr(fin_last_error(), bad[i].part) && strstr(fin_last_error(), bad[i].text),
                   "'%s': message '%s' lacks '%s'", bad[i].text, fin_last_error(), bad[i].part);
    }
    fin_log_capture(0);
    TEST_CLOSE(fin_config_real(config, "loads", "pressure"), 0.012, 0, 4e-16,
               "failed sets leave the value");
    TEST_CHECK(fin_config_int(config, "solver", "max_iterations") == 30, "unchanged");
    fin_config_destroy(&config);
    /* Over a file: a set key overrides the file's value (no duplicate error). */
    TEST_OK(fin_config_read(test_write_file("case.ini", good_case, 0), &config));
    TEST_OK(fin_config_set(config, "solver.max_iterations=40"));
    TEST_CHECK(fin_config_int(config, "solver", "max_iterations") == 40, "override");
    fin_config_destroy(&config);
}

/* JSON: to_json -> from_json -> to_json is the identity; INI write -> read too. */
static void test_config_json_and_ini_round_trip(void)
{
    fin_config *config = NULL, *back = NULL, *again = NULL;
    json_t *json = NULL, *json_back = NULL, *json_again = NULL;
    TEST_OK(fin_config_read(test_write_file("case.ini", good_case, 0), &config));
    json = fin_config_to_json(config);
    TEST_CHECK(json != NULL, "to_json");
    json_t *loads = json_object_get(json, "loads");
    TEST_CHECK(json_is_real(json_object_get(loads, "pressure")) &&
                   fabs(json_real_value(json_object_get(loads, "pressure")) - 0.0133322387415) <
                       1e-17,
               "pressure in MPa in JSON");
    TEST_CHECK(json_is_true(json_object_get(loads, "annulus_motion")), "bool in JSON");
    TEST_CHECK(json_integer_value(json_object_get(json_object_get(json, "solver"), "max_iterations")) == 30,
               "int in JSON");
    TEST_CHECK(json_array_size(json_object_get(json_object_get(json, "render"), "range")) == 2,
               "list in JSON");
    TEST_OK(fin_config_from_json(json, &back));
    json_back = fin_config_to_json(back);
    TEST_CHECK(json_equal(json, json_back), "JSON round trip");
    TEST_CHECK(fin_config_is_set(back, "loads", "pressure"), "keys from JSON are set");
    /* The INI text in internal units reads back to the same values. */
    char path[1100];
    snprintf(path, sizeof path, "%s/resolved.ini", test_tmp_dir());
    FILE *f = fopen(path, "w");
    TEST_CHECK(f != NULL, "open %s", path);
    fin_config_write(back, f, 0);
    fclose(f);
    TEST_OK(fin_config_read(path, &again));
    json_again = fin_config_to_json(again);
    TEST_CHECK(json_equal(json, json_again), "INI write/read round trip");
    /* Bad JSON */
    fin_config *none = NULL;
    fin_log_capture(1);
    json_t *bad = json_pack("{s{s s}}", "loads", "pressure", "13.3 kPa");
    TEST_CHECK(fin_config_from_json(bad, &none) == FIN_ERR_INPUT && !none, "string for a real");
    TEST_CHECK(strstr(fin_last_error(), "[loads] pressure"), "%s", fin_last_error());
    json_decref(bad);
    bad = json_pack("{s{s i}}", "solver", "max_iter", 3);
    TEST_CHECK(fin_config_from_json(bad, &none) == FIN_ERR_INPUT, "unknown key");
    json_decref(bad);
    bad = json_pack("{s{s f}}", "material", "thickness", -1.0);
    TEST_CHECK(fin_config_from_json(bad, &none) == FIN_ERR_INPUT, "out of range");
    json_decref(bad);
    bad = json_pack("{s{s s}}", "solver", "analysis", "quasi");
    TEST_CHECK(fin_config_from_json(bad, &none) == FIN_ERR_INPUT, "bad choice");
    json_decref(bad);
    bad = json_pack("[]");
    TEST_CHECK(fin_config_from_json(bad, &none) == FIN_ERR_FORMAT, "not an object");
    json_decref(bad);
    fin_log_capture(0);
    json_decref(json);
    json_decref(json_back);
    json_decref(json_again);
    fin_config_destroy(&config);
    fin_config_destroy(&back);
    fin_config_destroy(&again);
}

/* Fail the n-th allocation for every n: each read fails cleanly or succeeds, no leak. */
static void test_config_allocation_torture(void)
{
    const char *path = test_write_file("case.ini", good_case, 0);
    long before = fin_alloc_live_blocks();
    int succeeded = 0;
    long n = 0;
    fin_log_capture(1);
    for (n = 0; n < 5000 && !succeeded; n++) {
        fin_config *config = NULL;
        fin_alloc_fail_after(n, 0);
        int status = fin_config_read(path, &config);
        fin_alloc_fail_after(-1, 0);
        if (status == FIN_OK) {
            succeeded = 1;
            TEST_OK(fin_config_set(config, "solver.max_iterations=31"));
        } else
            TEST_CHECK(status == FIN_ERR_MEMORY && config == NULL,
                       "allocation %ld: status %d (%s)", n, status, fin_last_error());
        fin_config_destroy(&config);
        TEST_CHECK(fin_alloc_live_blocks() == before, "leak after failing allocation %ld", n);
    }
    for (n = 0; n < 50; n++) {
        fin_config *config = NULL;
        TEST_OK(fin_config_create_default(&config));
        fin_alloc_fail_after(n, 0);
        int status = fin_config_set(config, "enforce.omit_regions=commissure,belly");
        fin_alloc_fail_after(-1, 0);
        TEST_CHECK(status == FIN_OK || status == FIN_ERR_MEMORY, "set under failure: %d", status);
        fin_config_destroy(&config);
        TEST_CHECK(fin_alloc_live_blocks() == before, "leak in set after allocation %ld", n);
    }
    fin_log_capture(0);
    TEST_CHECK(succeeded, "the read never succeeded within 5000 allocations");
    /* the defaults alone allocate one text per string key: many failure points were hit */
    TEST_CHECK(n > 20, "only %ld allocations: was the torture armed?", n);
}

/* The table has a header, one row per key, and escapes '|'. */
static void test_config_table(void)
{
    char path[1100];
    snprintf(path, sizeof path, "%s/table.md", test_tmp_dir());
    FILE *f = fopen(path, "w+");
    TEST_CHECK(f != NULL, "open");
    fin_config_print_table(f);
    rewind(f);
    char line[2048];
    size_t rows = 0;
    int has_pressure = 0;
    while (fgets(line, sizeof line, f)) {
        rows++;
        if (strstr(line, "| `[loads]` | `pressure` | MPa | `13.3 kPa` |"))
            has_pressure = 1;
        TEST_CHECK(line[0] == '|' && strstr(line, "|\n"), "row %zu: %s", rows, line);
    }
    fclose(f);
    size_t keys = 0;
    while (fin_config_schema[keys].section)
        keys++;
    TEST_CHECK(rows == keys + 2, "%zu rows for %zu keys", rows, keys);
    TEST_CHECK(has_pressure, "pressure row");
}

/* fin_config_load: file then overrides; an override error leaves nothing. */
static void test_config_load(void)
{
    const char *sets[] = {"solver.max_iterations=12", "loads.pressure=5 kPa"};
    fin_config *config = NULL;
    TEST_OK(fin_config_load(test_write_file("case.ini", good_case, 0), 2, sets, &config));
    TEST_CHECK(fin_config_int(config, "solver", "max_iterations") == 12, "override");
    TEST_CLOSE(fin_config_real(config, "loads", "pressure"), 0.005, 0, 4e-16, "override");
    TEST_CHECK(fin_config_bool(config, "loads", "annulus_motion") == 1, "file value kept");
    fin_config_destroy(&config);
    TEST_OK(fin_config_load(NULL, 1, sets, &config));
    TEST_CHECK(fin_config_int(config, "solver", "max_iterations") == 12, "defaults + override");
    fin_config_destroy(&config);
    const char *bad[] = {"solver.max_iterations=x"};
    fin_log_capture(1);
    TEST_CHECK(fin_config_load(NULL, 1, bad, &config) == FIN_ERR_USAGE && config == NULL, "bad set");
    /* keys that must be ordered */
    const char *order[] = {"solver.dt_min=1 ms"};
    TEST_CHECK(fin_config_load(NULL, 1, order, &config) == FIN_ERR_INPUT && config == NULL,
               "dt_min > dt_initial accepted");
    TEST_CHECK(strstr(fin_last_error(), "[solver] dt_min (0.001 s) must be at most dt_initial (0.0001 s)"),
               "%s", fin_last_error());
    const char *taut[] = {"chordae.stretch_taut=1.01"};
    TEST_CHECK(fin_config_load(test_write_file("case.ini", "[solver]\n", 0), 1, taut, &config) ==
                       FIN_ERR_INPUT &&
                   strstr(fin_last_error(), "case.ini: [chordae] stretch_slack (1.01) must be less "
                                            "than stretch_taut (1.01)"),
               "%s", fin_last_error());
    fin_log_capture(0);
}

/* Run @p call in a child; it must abort with a message containing @p part. */
static int aborts_with(void (*call)(const fin_config *), const char *part)
{
    char path[1100];
    snprintf(path, sizeof path, "%s/abort.txt", test_tmp_dir());
    fflush(NULL);
    pid_t pid = fork();
    if (pid == 0) {
        if (!freopen(path, "w", stderr))
            _exit(99);
        fin_config *config = NULL;
        if (fin_config_create_default(&config) != FIN_OK)
            _exit(98);
        call(config);
        _exit(0); /* did not abort */
    }
    int wstatus = 0;
    if (pid < 0 || waitpid(pid, &wstatus, 0) != pid)
        return 0;
    char text[512] = "";
    FILE *f = fopen(path, "r");
    if (f) {
        size_t n = fread(text, 1, sizeof text - 1, f);
        text[n] = '\0';
        fclose(f);
    }
    if (!WIFSIGNALED(wstatus) || WTERMSIG(wstatus) != SIGABRT || !strstr(text, part)) {
        test_fail_at(__FILE__, __LINE__, "no abort naming '%s' (status %d): %s", part, wstatus,
                     text);
        return 0;
    }
    return 1;
}

static void call_unknown_key(const fin_config *c) { (void)fin_config_real(c, "solver", "max_iter"); }
static void call_wrong_type(const fin_config *c) { (void)fin_config_int(c, "loads", "pressure"); }
static void call_unknown_word(const fin_config *c)
{
    (void)fin_config_has_word(c, "enforce", "omit_regions", "leaflet");
}
static void call_unknown_set(const fin_config *c) { (void)fin_config_is_set(c, "nowhere", "x"); }

/* Asking for a key the schema lacks is a programming bug: abort naming it. */
static void test_config_accessor_bugs_abort(void)
{
    if (!aborts_with(call_unknown_key, "[solver] max_iter is not in the schema"))
        return;
    if (!aborts_with(call_wrong_type, "[loads] pressure has another type"))
        return;
    if (!aborts_with(call_unknown_word, "'leaflet' is not a choice of [enforce] omit_regions"))
        return;
    aborts_with(call_unknown_set, "[nowhere] x is not in the schema");
}

TEST_MAIN(TEST(test_config_defaults), TEST(test_config_load), TEST(test_config_accessor_bugs_abort), TEST(test_config_schema_well_formed),
          TEST(test_config_read_values), TEST(test_config_crlf_bom_and_blank_value),
          TEST(test_config_errors), TEST(test_config_long_lines), TEST(test_config_missing_file),
          TEST(test_config_set), TEST(test_config_json_and_ini_round_trip),
          TEST(test_config_allocation_torture), TEST(test_config_table))
