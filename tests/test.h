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
#include <stdint.h>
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
 * Copy the path of ../shared/data/<relative> (test_shared_data) into @p path
 * (@p size bytes) and return 1; when it is absent, mark the test skipped
 * ("<relative> not found in ../shared/data") and return 0.
 */
int test_shared_data_copy(const char *relative, char *path, size_t size);
/**
 * Run a shell command, capturing its stderr+stdout into @p output (may be
 * NULL); returns the exit status (or 128+signal).
 */
int test_run(char *output, size_t output_size, const char *format, ...)
    __attribute__((format(printf, 3, 4)));
/** 1 if a file exists. */
int test_file_exists(const char *path);
/** Number of entries of @p dir other than . and .. (-1 when it cannot be read). */
int test_count_entries(const char *dir);

/**
 * Write @p length bytes of @p content (strlen(content) when @p length is 0)
 * to @p name in @p dir (test_write_file: in a fresh test_tmp_dir()).
 * Returns the path, in a static buffer valid until the next call (a copy is
 * needed to keep it); when the file cannot be written the path is still
 * returned, so that reading it fails where the test reads it.
 */
const char *test_write_file_in(const char *dir, const char *name, const void *content, size_t length);
const char *test_write_file(const char *name, const void *content, size_t length);

/**
 * Run @p command (printf-style, as test_run, output into @p output) and
 * check that it exits with @p expected_status and, when @p expected_text is
 * not NULL, that its output contains that text.  On a mismatch it reports
 * the command, the status and the output as a failure at @p file:@p line
 * and returns 0; TEST_RUN_EXPECT ends the test then.
 */
int test_run_expect_at(const char *file, int line, char *output, size_t output_size, int expected_status,
                       const char *expected_text, const char *command, ...)
    __attribute__((format(printf, 7, 8)));
#define TEST_RUN_EXPECT(output, output_size, expected_status, expected_text, ...)                      \
    do {                                                                                          \
        if (!test_run_expect_at(__FILE__, __LINE__, output, output_size, expected_status,          \
                                expected_text, __VA_ARGS__))                                      \
            return;                                                                               \
    } while (0)

struct fin_mesh;
/** A mesh reader, as fin_mesh_read, fin_ply_read, fin_vtk_legacy_read... */
typedef int (*test_mesh_reader)(const char *path, struct fin_mesh **mesh);
/**
 * A malformed-input check: write @p content (as test_write_file) to @p name
 * and read it with @p reader, which must return @p expected_status, no mesh
 * and no leaked block, with a message (fin_last_error) that names the file
 * and contains @p place.  Messages are not captured here (the caller turns
 * fin_log_capture on around its cases).  On a mismatch it is reported at
 * @p file:@p line and 0 is returned; TEST_READ_FAILS ends the test then.
 */
int test_read_fails_at(const char *file, int line, test_mesh_reader reader, const char *name,
                       const void *content, size_t length, int expected_status, const char *place);
#define TEST_READ_FAILS(reader, name, content, length, expected_status, place)                         \
    do {                                                                                          \
        if (!test_read_fails_at(__FILE__, __LINE__, reader, name, content, length, expected_status, \
                                place))                                                           \
            return;                                                                               \
    } while (0)

/**
 * Deterministic uniform numbers in [0, 1) for fixtures (splitmix64, Steele,
 * Lea and Flood 2014): advances @p state, the test's seed.
 */
double test_uniform(uint64_t *state);

/**
 * Add the cells of an @p n x @p n grid of points numbered j*n + i to @p mesh:
 * quads (a, a+1, a+n+1, a+n) or, when @p quads is 0, each split into the
 * triangles (a, a+1, a+n+1) and (a, a+n+1, a+n).
 */
void test_grid_cells(struct fin_mesh *mesh, int n, int quads);

/**
 * UV sphere of radius @p r (mm): the poles and @p nlat - 1 rings of @p nlon
 * points at polar angles pi i / nlat and azimuths 2 pi (j + @p phase) / nlon;
 * triangle fans at the poles, and between rings quads (a, a+nlon, b+nlon, b)
 * or, when @p quads is 0, the triangles (a, a+nlon, b+nlon), (a, b+nlon, b).
 */
struct fin_mesh *test_uv_sphere(double r, int nlat, int nlon, double phase, int quads);

/** One try of an allocation torture: returns a FIN_ status and frees all it made. */
typedef int (*test_alloc_try)(void *context);
/**
 * The allocation torture (after SQLite's and CHOLMOD's): run @p attempt with
 * the n-th allocation failing (fin_alloc_fail_after(n, 0)) for n = 0, 1, ...
 * until it succeeds, at most @p max_tries times, with messages captured.
 * Every failed try must return FIN_ERR_MEMORY, fin_alloc_live_blocks() must
 * be back at its value from before the first try after every try, and one
 * try must succeed.  On a failure it is reported at @p file:@p line naming
 * @p what, and 0 is returned; TEST_ALLOC_TORTURE ends the test then.
 */
int test_alloc_torture_at(const char *file, int line, const char *what, long max_tries,
                          test_alloc_try attempt, void *context);
#define TEST_ALLOC_TORTURE(what, max_tries, attempt, context)                                         \
    do {                                                                                          \
        if (!test_alloc_torture_at(__FILE__, __LINE__, what, max_tries, attempt, context))         \
            return;                                                                               \
    } while (0)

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
