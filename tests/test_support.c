/* test_support.c: the harness behind test.h.
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#include "test.h"

#include "log.h"
#include "mesh.h"

#include <dirent.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

static const char *current_test = "";
static int current_failed = 0;
static int current_skipped = 0;
static int any_failed = 0;
static char tmp_root[512];
static char tmp_dir[1024];
static int tmp_counter = 0;

int test_failed(void) { return current_failed; }

void test_fail_at(const char *file, int line, const char *format, ...)
{
    va_list args;
    fprintf(stdout, "FAIL %s (%s:%d): ", current_test, file, line);
    va_start(args, format);
    vfprintf(stdout, format, args);
    va_end(args);
    fputc('\n', stdout);
    fflush(stdout);
    current_failed = 1;
    any_failed = 1;
}

void test_skip(const char *format, ...)
{
    va_list args;
    fprintf(stdout, "SKIP %s: ", current_test);
    va_start(args, format);
    vfprintf(stdout, format, args);
    va_end(args);
    fputc('\n', stdout);
    fflush(stdout);
    current_skipped = 1;
}

const char *test_bin_dir(void)
{
    const char *dir = getenv("FINESSE_BIN");
    return dir && *dir ? dir : "bin";
}

const char *test_tmp_dir(void)
{
    if (!tmp_root[0]) {
        const char *base = getenv("TMPDIR");
        snprintf(tmp_root, sizeof tmp_root, "%s/finesse-test-XXXXXX", base && *base ? base : "/tmp");
        if (!mkdtemp(tmp_root)) {
            perror("mkdtemp");
            exit(1);
        }
    }
    snprintf(tmp_dir, sizeof tmp_dir, "%s/%d-%s", tmp_root, tmp_counter++, current_test);
    mkdir(tmp_dir, 0755);
    return tmp_dir;
}

const char *test_shared_data(const char *relative)
{
    static char path[1024];
    const char *roots[] = {getenv("FINESSE_SHARED_DATA"), "../shared/data", "../../shared/data"};
    for (size_t i = 0; i < sizeof roots / sizeof roots[0]; i++) {
        if (!roots[i])
            continue;
        snprintf(path, sizeof path, "%s/%s", roots[i], relative);
        if (access(path, R_OK) == 0)
            return path;
    }
    return NULL;
}

int test_shared_data_copy(const char *relative, char *path, size_t size)
{
    const char *found = test_shared_data(relative);
    if (!found) {
        test_skip("%s not found in ../shared/data", relative);
        return 0;
    }
    snprintf(path, size, "%s", found);
    return 1;
}

int test_file_exists(const char *path) { return access(path, F_OK) == 0; }

int test_count_entries(const char *dir)
{
    DIR *d = opendir(dir);
    int n = 0;
    if (!d)
        return -1;
    for (struct dirent *e; (e = readdir(d));)
        if (strcmp(e->d_name, ".") != 0 && strcmp(e->d_name, ".."))
            n++;
    closedir(d);
    return n;
}

int test_run(char *output, size_t output_size, const char *format, ...)
{
    char command[8192];
    va_list args;
    va_start(args, format);
    vsnprintf(command, sizeof command, format, args);
    va_end(args);
    char full[8300];
    snprintf(full, sizeof full, "( %s ) 2>&1", command);
    FILE *pipe = popen(full, "r");
    if (!pipe)
        return -1;
    size_t used = 0;
    char chunk[4096];
    size_t got;
    while ((got = fread(chunk, 1, sizeof chunk, pipe)) > 0) {
        if (output && used + 1 < output_size) {
            size_t take = got < output_size - 1 - used ? got : output_size - 1 - used;
            memcpy(output + used, chunk, take);
            used += take;
        }
    }
    if (output && output_size)
        output[used] = '\0';
    int status = pclose(pipe);
    if (status == -1)
        return -1;
    if (WIFEXITED(status))
        return WEXITSTATUS(status);
    if (WIFSIGNALED(status))
        return 128 + WTERMSIG(status);
    return -1;
}

const char *test_write_file_in(const char *dir, const char *name, const void *content, size_t length)
{
    static char path[1200];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    FILE *f = fopen(path, "wb");
    if (!f)
        return path;
    fwrite(content, 1, length ? length : strlen(content), f);
    fclose(f);
    return path;
}

const char *test_write_file(const char *name, const void *content, size_t length)
{
    return test_write_file_in(test_tmp_dir(), name, content, length);
}

int test_run_expect_at(const char *file, int line, char *output, size_t output_size, int expected_status,
                       const char *expected_text, const char *command, ...)
{
    char text[8192];
    va_list args;
    va_start(args, command);
    vsnprintf(text, sizeof text, command, args);
    va_end(args);
    int status = test_run(output, output_size, "%s", text);
    if (status == expected_status && (!expected_text || strstr(output, expected_text)))
        return 1;
    test_fail_at(file, line, "%s: exit %d (expected %d%s%s%s): %s", text, status, expected_status,
                 expected_text ? ", output with '" : "", expected_text ? expected_text : "",
                 expected_text ? "'" : "", output);
    return 0;
}

double test_uniform(uint64_t *state)
{
    uint64_t z = (*state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return (double)(z >> 11) * 0x1.0p-53;
}

void test_grid_cells(fin_mesh *mesh, int n, int quads)
{
    for (int j = 0; j + 1 < n; j++)
        for (int i = 0; i + 1 < n; i++) {
            int64_t a = j * n + i, b = a + 1, c = a + n + 1, d = a + n;
            if (quads) {
                int64_t q[4] = {a, b, c, d};
                fin_mesh_add_cell(mesh, FIN_CELL_QUAD, 4, q);
            } else {
                int64_t t1[3] = {a, b, c}, t2[3] = {a, c, d};
                fin_mesh_add_cell(mesh, FIN_CELL_TRIANGLE, 3, t1);
                fin_mesh_add_cell(mesh, FIN_CELL_TRIANGLE, 3, t2);
            }
        }
}

fin_mesh *test_uv_sphere(double r, int nlat, int nlon, double phase, int quads)
{
    fin_mesh *m = NULL;
    fin_mesh_create(&m);
    size_t n = (size_t)(nlat - 1) * (size_t)nlon + 2;
    double *xyz = malloc(3 * n * sizeof *xyz);
    xyz[0] = 0, xyz[1] = 0, xyz[2] = r;
    for (int i = 1; i < nlat; i++)
        for (int j = 0; j < nlon; j++) {
            double th = M_PI * i / nlat, ph = 2 * M_PI * (j + phase) / nlon;
            double *p = xyz + 3 * (1 + (size_t)(i - 1) * (size_t)nlon + (size_t)j);
            p[0] = r * sin(th) * cos(ph), p[1] = r * sin(th) * sin(ph), p[2] = r * cos(th);
        }
    xyz[3 * (n - 1)] = 0, xyz[3 * (n - 1) + 1] = 0, xyz[3 * (n - 1) + 2] = -r;
    fin_mesh_set_points(m, n, xyz);
    free(xyz);
    for (int j = 0; j < nlon; j++) {
        int64_t t[3] = {0, 1 + j, 1 + (j + 1) % nlon};
        fin_mesh_add_cell(m, FIN_CELL_TRIANGLE, 3, t);
        int64_t base = 1 + (int64_t)(nlat - 2) * nlon;
        int64_t s[3] = {(int64_t)n - 1, base + (j + 1) % nlon, base + j};
        fin_mesh_add_cell(m, FIN_CELL_TRIANGLE, 3, s);
    }
    for (int i = 1; i + 1 < nlat; i++)
        for (int j = 0; j < nlon; j++) {
            int64_t a = 1 + (int64_t)(i - 1) * nlon + j, b = 1 + (int64_t)(i - 1) * nlon + (j + 1) % nlon;
            int64_t c = b + nlon, d = a + nlon;
            if (quads) {
                int64_t q[4] = {a, d, c, b};
                fin_mesh_add_cell(m, FIN_CELL_QUAD, 4, q);
            } else {
                int64_t t1[3] = {a, d, c}, t2[3] = {a, c, b};
                fin_mesh_add_cell(m, FIN_CELL_TRIANGLE, 3, t1);
                fin_mesh_add_cell(m, FIN_CELL_TRIANGLE, 3, t2);
            }
        }
    return m;
}

int test_read_fails_at(const char *file, int line, test_mesh_reader reader, const char *name,
                       const void *content, size_t length, int expected_status, const char *place)
{
    char path[1200];
    snprintf(path, sizeof path, "%s", test_write_file(name, content, length));
    fin_mesh *m = NULL;
    long before = fin_alloc_live_blocks();
    int status = reader(path, &m);
    const char *message = fin_last_error();
    if (status != expected_status)
        test_fail_at(file, line, "%s: status %d, expected %d (%s)", name, status, expected_status, message);
    else if (m != NULL || fin_alloc_live_blocks() != before)
        test_fail_at(file, line, "%s: no mesh, no leak", name);
    else if (strstr(message, path) == NULL)
        test_fail_at(file, line, "%s: message names the file: %s", name, message);
    else if (strstr(message, place) == NULL)
        test_fail_at(file, line, "%s: message '%s' lacks '%s'", name, message, place);
    else
        return 1;
    fin_mesh_destroy(&m);
    return 0;
}

int test_alloc_torture_at(const char *file, int line, const char *what, long max_tries,
                          test_alloc_try attempt, void *context)
{
    long before = fin_alloc_live_blocks();
    int ok = 1, succeeded = 0;
    fin_log_capture(1);
    for (long n = 0; n < max_tries && ok && !succeeded; n++) {
        fin_alloc_fail_after(n, 0);
        int status = attempt(context);
        fin_alloc_fail_after(-1, 0);
        succeeded = status == FIN_OK;
        if (!succeeded && status != FIN_ERR_MEMORY) {
            test_fail_at(file, line, "%s: failing allocation %ld gave status %d (%s)", what, n, status,
                         fin_last_error());
            ok = 0;
        } else if (fin_alloc_live_blocks() != before) {
            test_fail_at(file, line, "%s: leak after failing allocation %ld", what, n);
            ok = 0;
        }
    }
    fin_log_capture(0);
    if (ok && !succeeded) {
        test_fail_at(file, line, "%s: never succeeded within %ld allocations", what, max_tries);
        ok = 0;
    }
    return ok;
}

int test_main(int argc, char **argv, const struct test_case *cases, size_t n)
{
    int passed = 0, failed = 0, skipped = 0;
    const char *only = argc > 1 ? argv[1] : NULL;
    for (size_t i = 0; i < n; i++) {
        if (only && !strstr(cases[i].name, only))
            continue;
        current_test = cases[i].name;
        current_failed = 0;
        current_skipped = 0;
        cases[i].run();
        if (current_failed)
            failed++;
        else if (current_skipped)
            skipped++;
        else
            passed++;
    }
    if (tmp_root[0] && !any_failed) {
        char command[600];
        snprintf(command, sizeof command, "rm -rf '%s'", tmp_root);
        if (system(command) != 0)
            fprintf(stdout, "note: could not remove %s\n", tmp_root);
    } else if (tmp_root[0]) {
        fprintf(stdout, "note: scratch files kept in %s\n", tmp_root);
    }
    fprintf(stdout, "RESULT %d %d %d\n", passed, failed, skipped);
    return failed ? 1 : 0;
}
