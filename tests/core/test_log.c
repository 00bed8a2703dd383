/* test_log.c: error capture in core/log.c.
 *
 * A captured fin_error() is stored (fin_last_error) and not printed; the
 * capture returns its previous setting so that a capture inside a capture
 * (finesse-enforce captures its Newton solves, Newton captures its
 * factorizations) leaves the outer one on; warnings are held back too, while
 * progress lines (stdout) still print.  stderr is sent to a file to see what
 * is printed.
 */
#include "log.h"
#include "test.h"

#include <stdio.h>
#include <string.h>
#include <unistd.h>

/* Bytes written to stderr while fn runs. */
static long stderr_bytes(void (*fn)(void))
{
    char path[1024];
    snprintf(path, sizeof path, "%s/stderr.txt", test_tmp_dir());
    fflush(stderr);
    int saved = dup(fileno(stderr));
    FILE *file = fopen(path, "w");
    if (saved < 0 || !file)
        return -1;
    dup2(fileno(file), fileno(stderr));
    fn();
    fflush(stderr);
    dup2(saved, fileno(stderr));
    close(saved);
    fclose(file);
    file = fopen(path, "r");
    if (!file)
        return -1;
    fseek(file, 0, SEEK_END);
    long bytes = ftell(file);
    fclose(file);
    return bytes;
}

static void raise_uncaptured(void) { fin_error(FIN_ERR_NUMERIC, "visible %d", 1); }

static void raise_nested(void)
{
    int outer = fin_log_capture(1);
    int inner = fin_log_capture(1); /* a nested capture, e.g. Newton's factorization */
    fin_error(FIN_ERR_NUMERIC, "inner %d", 2);
    fin_log_capture(inner); /* restores "on": the outer capture is still active */
    fin_error(FIN_ERR_NUMERIC, "outer %d", 3);
    fin_log_capture(outer);
}

static void info_under_capture(void)
{
    int was = fin_log_capture(1);
    fin_info("progress line %d", 4); /* to stdout, not stderr */
    fin_warning("held back %d", 5);
    fin_log_capture(was);
}

static void test_capture_nests(void)
{
    fin_log_capture(0);
    TEST_CHECK(stderr_bytes(raise_uncaptured) > 0, "an uncaptured error is printed");
    TEST_CHECK(stderr_bytes(raise_nested) == 0, "errors inside nested captures are not printed");
    TEST_CHECK(strcmp(fin_last_error(), "outer 3") == 0, "last error kept: '%s'", fin_last_error());
    TEST_CHECK(fin_log_capture(0) == 0, "capture off again after the nested pair");
    TEST_CHECK(stderr_bytes(info_under_capture) == 0, "a warning under a capture is not printed");
}

TEST_MAIN(TEST(test_capture_nests))
