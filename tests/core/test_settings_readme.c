/* test_settings_readme.c: the README's settings table is the one the code prints,
 * and finesse-settings behaves as documented (exit codes, messages).
 *
 * README.md (at the repository root, the working directory of tests/run) must
 * hold, between the lines "<!-- settings-table:begin -->" and
 * "<!-- settings-table:end -->", a blank line, exactly the output of
 * `finesse-settings table`, and a blank line: what
 * pipeline/update-readme-settings writes.  docs/readme/settings.md (the
 * fragment the lead merges into the README) is held to the same rule.
 */
#include "fileio.h"
#include "log.h"
#include "test.h"

#include <stdlib.h>
#include <string.h>

static const char begin_marker[] = "<!-- settings-table:begin -->\n";
static const char end_marker[] = "<!-- settings-table:end -->";

static char table[1 << 18];

/* The current table from the stage; 0 on failure (test failed). */
static int current_table(void)
{
    int rc = test_run(table, sizeof table, "'%s/finesse-settings' table", test_bin_dir());
    if (rc != 0) {
        test_fail_at(__FILE__, __LINE__, "finesse-settings table exited %d: %.300s", rc, table);
        return 0;
    }
    if (strlen(table) + 1 >= sizeof table) {
        test_fail_at(__FILE__, __LINE__, "table longer than the test's buffer");
        return 0;
    }
    return 1;
}

/* Check that @p path holds the current table between the markers. */
static void check_file(const char *path)
{
    char *text = NULL;
    size_t size = 0;
    if (!current_table())
        return;
    fin_log_capture(1);
    int status = fin_file_read_all(path, &text, &size);
    fin_log_capture(0);
    TEST_CHECK(status == FIN_OK, "%s cannot be read (%s); run the tests from the repository root",
               path, fin_last_error());
    const char *begin = strstr(text, begin_marker);
    const char *end = begin ? strstr(begin, end_marker) : NULL;
    if (!begin || !end || (begin != text && begin[-1] != '\n')) {
        test_fail_at(__FILE__, __LINE__,
                     "%s has no settings table: add the two lines\n"
                     "    <!-- settings-table:begin -->\n    <!-- settings-table:end -->\n"
                     "where the table belongs and run pipeline/update-readme-settings %s "
                     "(after make)",
                     path, path);
        fin_free(text);
        return;
    }
    begin += strlen(begin_marker);
    size_t length = (size_t)(end - begin);
    size_t expected = strlen(table) + 2;
    int same = length == expected && begin[0] == '\n' &&
               memcmp(begin + 1, table, strlen(table)) == 0 && begin[length - 1] == '\n';
    if (!same) {
        /* name the first differing line */
        const char *a = begin + (begin[0] == '\n'), *b = table;
        int line = 1;
        while (*a && *b && *a == *b && a < end) {
            if (*a == '\n')
                line++;
            a++;
            b++;
        }
        test_fail_at(__FILE__, __LINE__,
                     "%s: the settings table differs from `finesse-settings table` at its line "
                     "%d (file has '%.60s', code prints '%.60s'); regenerate it with "
                     "pipeline/update-readme-settings (after make)",
                     path, line, a, b);
    }
    fin_free(text);
}

static void test_readme_table_matches_code(void)
{
    check_file("README.md");
}

static void test_readme_fragment_matches_code(void)
{
    check_file("docs/readme/settings.md");
}

/* The stage's command line: exit 0 / 1 / 2 and one clear message. */
static void test_settings_stage(void)
{
    char out[1 << 14];
    const char *bin = test_bin_dir();
    char path[1100];
    snprintf(path, sizeof path, "%s/case.ini", test_tmp_dir());
    FILE *f = fopen(path, "w");
    TEST_CHECK(f != NULL, "write %s", path);
    fputs("[loads]\npressure = 100 mmHg\n[solver]\nanalysis = static\n", f);
    fclose(f);
    int rc = test_run(out, sizeof out, "'%s/finesse-settings' check '%s' --set material.c0=200kPa",
                      bin, path);
    TEST_CHECK(rc == 0, "check exited %d: %s", rc, out);
    TEST_CHECK(strstr(out, "pressure = 0.0133322387415") && strstr(out, "c0 = 0.2 MPa") &&
                   strstr(out, "analysis = static") && strstr(out, "thickness = 0.39 mm"),
               "resolved settings in internal units:\n%s", out);
    rc = test_run(out, sizeof out, "'%s/finesse-settings' check '%s' --changed", bin, path);
    TEST_CHECK(rc == 0 && !strstr(out, "thickness"), "--changed prints only given keys:\n%s", out);
    rc = test_run(out, sizeof out, "'%s/finesse-settings' check '%s' --set solver.max_iter=3", bin,
                  path);
    TEST_CHECK(rc == 1 && strstr(out, "did you mean [solver] max_iterations?") &&
                   !strstr(out, "[loads]"),
               "bad --set: exit %d, output:\n%s", rc, out);
    f = fopen(path, "w");
    TEST_CHECK(f != NULL, "write %s", path);
    fputs("[loads]\npressure = 13.3\n", f);
    fclose(f);
    rc = test_run(out, sizeof out, "'%s/finesse-settings' check '%s'", bin, path);
    TEST_CHECK(rc == 1 && strstr(out, "case.ini: line 2") &&
                   strstr(out, "missing unit: expected a stress such as 13.3 kPa"),
               "bad file: exit %d, output:\n%s", rc, out);
    TEST_RUN_EXPECT(out, sizeof out, 1, "none.ini", "'%s/finesse-settings' json '%s/none.ini'", bin, test_tmp_dir());
    TEST_RUN_EXPECT(out, sizeof out, 0, "usage:", "'%s/finesse-settings' -h", bin);
    TEST_RUN_EXPECT(out, sizeof out, 2, "missing command", "'%s/finesse-settings'", bin);
    rc = test_run(out, sizeof out, "'%s/finesse-settings' frobnicate", bin);
    TEST_CHECK(rc == 2, "bad command: exit %d", rc);
    TEST_RUN_EXPECT(out, sizeof out, 2, "needs a case file", "'%s/finesse-settings' check", bin);
    TEST_RUN_EXPECT(out, sizeof out, 2, "unknown option '--bogus'", "'%s/finesse-settings' table --bogus", bin);
    TEST_RUN_EXPECT(out, sizeof out, 0, "[enforce]\n", "'%s/finesse-settings' defaults", bin);
}

TEST_MAIN(TEST(test_readme_table_matches_code), TEST(test_readme_fragment_matches_code),
          TEST(test_settings_stage))
