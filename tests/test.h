/* test.h: a small test harness.
 *
 * A test file defines static void functions and ends with
 *     TEST_MAIN(TEST(test_one), TEST(test_two))
 * Each test is silent on success.  A failing check prints file:line and what
 * differs, and ends that test.  TEST_CLOSE states the tolerance and its reason,
 * which is printed on failure.  test_skip() marks the running test skipped
 * (for example when ../shared/data is absent) with the reason printed.
 * The executable's last line is "RESULT <passed> <failed> <skipped>", which
 * tests/run adds up into "N passed, N failed, N skipped".
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#ifndef FIN_TEST_H
#define FIN_TEST_H

#include <math.h>
#include <stddef.h>
#include <stdio.h>

typedef void (*test_function)(void);
struct test_case {
    const char *name;
    test_function run;
};

int test_main(int argc, char **argv, const struct test_case *cases, size_t n);
void test_fail_at(const char *file, int line, const char *format, ...)
    __attribute__((format(printf, 3, 4)));
/** Mark the running test skipped, saying why; the test should return after it. */
void test_skip(const char *format, ...) __attribute__((format(printf, 1, 2)));
/** 1 once the running test has failed (checks after a failure are skipped). */
int test_failed(void);

/** Directory of the stage executables (env FINESSE_BIN, default "bin"). */
const char *test_bin_dir(void);
/** A fresh empty scratch directory for this test (removed at exit unless it failed). */
const char *test_tmp_dir(void);
/** Path of ../shared/data/<relative> if it exists (NULL otherwise: skip the test). */
const char *test_shared_data(const char *relative);
/**
 * Run a shell command, capturing its stderr+stdout into @p output (may be
 * NULL); returns the exit status (or 128+signal).
 */
int test_run(char *output, size_t output_size, const char *format, ...)
    __attribute__((format(printf, 3, 4)));
/** 1 if a file exists. */
int test_file_exists(const char *path);

#define TEST(fn) { #fn, fn }
#define TEST_MAIN(...)                                                              \
    int main(int argc, char **argv)                                                 \
    {                                                                               \
        static const struct test_case cases_[] = {__VA_ARGS__};                     \
        return test_main(argc, argv, cases_, sizeof cases_ / sizeof cases_[0]);     \
    }

/** Check a condition; on failure print the message and end the test. */
#define TEST_CHECK(cond, ...)                                                       \
    do {                                                                            \
        if (!(cond)) {                                                              \
            test_fail_at(__FILE__, __LINE__, __VA_ARGS__);                          \
            return;                                                                 \
        }                                                                           \
    } while (0)

/** Check a status code is FIN_OK (0); on failure print it and fin_last_error(). */
#define TEST_OK(expr)                                                               \
    do {                                                                            \
        int test_status_ = (expr);                                                  \
        if (test_status_ != 0) {                                                    \
            test_fail_at(__FILE__, __LINE__, "%s returned %d: %s", #expr,           \
                         test_status_, fin_last_error());                           \
            return;                                                                 \
        }                                                                           \
    } while (0)

/**
 * |actual - expected| <= tol_abs + tol_rel*|expected|, with the reason for the
 * tolerance as a string (printed on failure).
 */
#define TEST_CLOSE(actual, expected, tol_abs, tol_rel, reason)                      \
    do {                                                                            \
        double test_a_ = (actual), test_e_ = (expected);                            \
        double test_tol_ = (tol_abs) + (tol_rel) * fabs(test_e_);                  \
        if (!(fabs(test_a_ - test_e_) <= test_tol_)) {                              \
            test_fail_at(__FILE__, __LINE__,                                        \
                         "%s = %.15g, expected %.15g (|diff| %.3g > tol %.3g: %s)", \
                         #actual, test_a_, test_e_, fabs(test_a_ - test_e_),        \
                         test_tol_, reason);                                        \
            return;                                                                 \
        }                                                                           \
    } while (0)

#endif /* FIN_TEST_H */
