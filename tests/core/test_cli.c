/* test_cli.c: the shared command-line handling (core/cli.c).
 *
 * A parse() written the way the stages write theirs runs over fixed argv
 * lists; the checks are the recorded options, the number of problems (every
 * bad option is counted, not only the first) and the exact messages, which
 * the stages' usage tests also pin down through their executables.
 */
#include "cli.h"
#include "log.h"
#include "test.h"

#include <string.h>

typedef struct sample_ctrl {
    const char *output;
    const char *sets[2];
    int n_sets;
    int flag;
} sample_ctrl;

static int sample_parse(int argc, char **argv, sample_ctrl *ctrl, fin_cli *cli)
{
    const char *value;
    fin_cli_init(cli, "finesse-sample", argc, argv);
    for (const char *arg; (arg = fin_cli_next(cli));) {
        if (fin_cli_standard(cli, arg))
            continue;
        else if (strcmp(arg, "-o") == 0)
            fin_cli_value(cli, &ctrl->output, ": expected a file name");
        else if (strcmp(arg, "--set") == 0) {
            if (fin_cli_value(cli, &value, " needs a value") && !fin_cli_add_set(ctrl->sets, &ctrl->n_sets, 2, value))
                fin_cli_error(cli, "too many --set options");
        } else if (strcmp(arg, "--flag") == 0)
            ctrl->flag = 1;
        else if (fin_cli_is_option(arg))
            fin_cli_unknown(cli, arg);
        else
            fin_cli_positional(cli, arg, 2, "IN and OUT");
    }
    if (!cli->help)
        fin_cli_require_positional(cli, 2, "IN and OUT file names");
    return fin_cli_status(cli);
}

static void test_cli_good(void)
{
    char *argv[] = {"prog", "-v", "in.vtk", "--set", "a.b=1", "-o", "x.vtkhdf", "--flag", "-", NULL};
    sample_ctrl ctrl = {0};
    fin_cli cli;
    TEST_OK(sample_parse(9, argv, &ctrl, &cli));
    TEST_CHECK(cli.verbosity == FIN_VERBOSE && !cli.help && cli.errors == 0, "standard options");
    TEST_CHECK(ctrl.output && strcmp(ctrl.output, "x.vtkhdf") == 0 && ctrl.flag, "-o and --flag");
    TEST_CHECK(ctrl.n_sets == 1 && strcmp(ctrl.sets[0], "a.b=1") == 0, "--set collected");
    TEST_CHECK(cli.n_positional == 2 && strcmp(cli.positional[0], "in.vtk") == 0 &&
                   strcmp(cli.positional[1], "-") == 0,
               "positional arguments, \"-\" among them");
}

static void test_cli_every_problem_reported(void)
{
    char *argv[] = {"prog", "--bogus", "a", "b", "c", "--set", "1", "--set", "2", "--set", "3", "-q", "-o", NULL};
    sample_ctrl ctrl = {.output = "kept"};
    fin_cli cli;
    fin_log_capture(1);
    int status = sample_parse(13, argv, &ctrl, &cli);
    fin_log_capture(0);
    TEST_CHECK(status == FIN_ERR_USAGE, "status %d", status);
    /* --bogus, c, the third --set, -o without a value */
    TEST_CHECK(cli.errors == 4, "%d problems counted, expected 4", cli.errors);
    TEST_CHECK(strcmp(fin_last_error(), "-o: expected a file name") == 0, "last message: %s", fin_last_error());
    TEST_CHECK(strcmp(ctrl.output, "kept") == 0, "a missing value leaves the option as it was");
    TEST_CHECK(cli.verbosity == FIN_QUIET && ctrl.n_sets == 2, "the good options still count");
}

static void test_cli_messages(void)
{
    fin_cli cli;
    char *argv[] = {"prog", NULL};
    fin_cli_init(&cli, "finesse-sample", 1, argv);
    fin_log_capture(1);
    fin_cli_unknown(&cli, "--zap");
    TEST_CHECK(strcmp(fin_last_error(), "unknown option --zap (see finesse-sample -h)") == 0, "%s", fin_last_error());
    fin_cli_positional(&cli, "one", 0, "nothing");
    TEST_CHECK(strcmp(fin_last_error(), "unexpected argument one: expected nothing only") == 0, "%s",
               fin_last_error());
    TEST_CHECK(!fin_cli_require_positional(&cli, 1, "IN"), "missing IN");
    TEST_CHECK(strcmp(fin_last_error(), "expected IN (see finesse-sample -h)") == 0, "%s", fin_last_error());
    const char *value = "unchanged";
    TEST_CHECK(!fin_cli_value(&cli, &value, " needs a value") && cli.errors == 4, "no value at the end of argv");
    fin_log_capture(0);
    TEST_CHECK(strcmp(value, "unchanged") == 0, "value untouched");
    TEST_CHECK(strcmp(fin_last_error(), "prog needs a value") == 0, "%s", fin_last_error());
    TEST_CHECK(!fin_cli_is_option("-") && fin_cli_is_option("-x") && !fin_cli_is_option("x"), "option shapes");
    TEST_CHECK(fin_cli_exit_code(FIN_OK) == 0 && fin_cli_exit_code(FIN_ERR_USAGE) == 2 &&
                   fin_cli_exit_code(FIN_ERR_IO) == 1 && fin_cli_exit_code(FIN_ERR_MEMORY) == 1,
               "exit codes 0, 2, 1");
}

static void test_cli_help(void)
{
    char *argv[] = {"prog", "--help", NULL};
    sample_ctrl ctrl = {0};
    fin_cli cli;
    TEST_OK(sample_parse(2, argv, &ctrl, &cli));
    TEST_CHECK(cli.help && cli.errors == 0, "help given: positional arguments not required");
}

TEST_MAIN(TEST(test_cli_good), TEST(test_cli_every_problem_reported), TEST(test_cli_messages), TEST(test_cli_help))
