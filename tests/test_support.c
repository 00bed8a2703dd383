/* test_support.c: the harness behind test.h.
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#include "test.h"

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

int test_file_exists(const char *path) { return access(path, F_OK) == 0; }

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
