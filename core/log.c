/* log.c: messages, status names and the allocation layer (see log.h).
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#include "log.h"

#include <limits.h>
#include <malloc.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char *log_program = "finesse";
static int log_level = FIN_NORMAL;
static int log_capture_only = 0;
static char log_last_error[1024];

void fin_log_init(const char *program) { log_program = program ? program : "finesse"; }
void fin_log_set_verbosity(int level) { log_level = level; }
int fin_log_verbosity(void) { return log_level; }
int fin_log_capture(int on)
{
    int was = log_capture_only;
    log_capture_only = on;
    return was;
}
const char *fin_last_error(void) { return log_last_error; }
void fin_clear_error(void) { log_last_error[0] = '\0'; }

int fin_error(int status, const char *format, ...)
{
    va_list args;
    va_start(args, format);
    vsnprintf(log_last_error, sizeof log_last_error, format, args);
    va_end(args);
    if (!log_capture_only) {
        fprintf(stderr, "%s: error: %s\n", log_program, log_last_error);
        fflush(stderr);
    }
    return status;
}

/* Under a capture only warnings are held back (with the errors): progress and
 * verbose lines still print, so a captured long solve (an AL pass of
 * finesse-enforce) shows that it is working. */
static void log_message(int min_level, const char *kind, const char *format, va_list args)
{
    if (log_level < min_level || (log_capture_only && kind))
        return;
    FILE *stream = kind ? stderr : stdout;
    if (kind)
        fprintf(stream, "%s: %s: ", log_program, kind);
    vfprintf(stream, format, args);
    fputc('\n', stream);
    fflush(stream);
}

void fin_warning(const char *format, ...)
{
    va_list args;
    va_start(args, format);
    log_message(FIN_NORMAL, "warning", format, args);
    va_end(args);
}

void fin_info(const char *format, ...)
{
    va_list args;
    va_start(args, format);
    log_message(FIN_NORMAL, NULL, format, args);
    va_end(args);
}

void fin_verbose(const char *format, ...)
{
    va_list args;
    va_start(args, format);
    log_message(FIN_VERBOSE, NULL, format, args);
    va_end(args);
}

void fin_progress(const char *format, ...)
{
    va_list args;
    va_start(args, format);
    log_message(FIN_NORMAL, NULL, format, args);
    va_end(args);
}

const char *fin_status_name(int status)
{
    switch (status) {
    case FIN_OK: return "ok";
    case FIN_ERR_USAGE: return "usage error";
    case FIN_ERR_IO: return "i/o error";
    case FIN_ERR_FORMAT: return "format error";
    case FIN_ERR_INPUT: return "invalid input";
    case FIN_ERR_MEMORY: return "out of memory";
    case FIN_ERR_NUMERIC: return "numerical failure";
    case FIN_ERR_CONVERGENCE: return "no convergence";
    case FIN_ERR_INTERNAL: return "internal error";
    default: return "unknown status";
    }
}

void fin_log_trace(const char *file, int line, const char *function, int status)
{
    if (log_level >= FIN_VERBOSE && !log_capture_only)
        fprintf(stderr, "%s:   from %s:%d (%s): %s\n", log_program, file, line, function,
                fin_status_name(status));
}

/* --- allocation layer ---------------------------------------------------- */

static long alloc_countdown = -1; /* < 0: disarmed */
static int alloc_persistent = 0;
static long alloc_live = 0;

static int alloc_should_fail(void)
{
    long left = __atomic_load_n(&alloc_countdown, __ATOMIC_RELAXED);
    if (left < 0)
        return 0;
    if (left == 0) {
        if (!alloc_persistent)
            __atomic_store_n(&alloc_countdown, -1, __ATOMIC_RELAXED);
        return 1;
    }
    __atomic_fetch_sub(&alloc_countdown, 1, __ATOMIC_RELAXED);
    return 0;
}

void fin_alloc_fail_after(long n, int persistent)
{
    alloc_persistent = persistent;
    __atomic_store_n(&alloc_countdown, n, __ATOMIC_RELAXED);
}

int fin_alloc_keep_freed_memory(size_t largest)
{
    int threshold = largest > (size_t)INT_MAX ? INT_MAX : (int)largest;
    return mallopt(M_MMAP_THRESHOLD, threshold) && mallopt(M_TRIM_THRESHOLD, threshold);
}

long fin_alloc_live_blocks(void) { return __atomic_load_n(&alloc_live, __ATOMIC_RELAXED); }

void *fin_malloc(size_t size)
{
    if (alloc_should_fail())
        return NULL;
    void *block = malloc(size ? size : 1);
    if (block)
        __atomic_fetch_add(&alloc_live, 1, __ATOMIC_RELAXED);
    return block;
}

void *fin_calloc(size_t count, size_t size)
{
    if (size && count > SIZE_MAX / size)
        return NULL;
    if (alloc_should_fail())
        return NULL;
    void *block = calloc(count ? count : 1, size ? size : 1);
    if (block)
        __atomic_fetch_add(&alloc_live, 1, __ATOMIC_RELAXED);
    return block;
}

void *fin_realloc(void *block, size_t size)
{
    if (alloc_should_fail())
        return NULL;
    void *grown = realloc(block, size ? size : 1);
    if (grown && !block)
        __atomic_fetch_add(&alloc_live, 1, __ATOMIC_RELAXED);
    return grown;
}

void *fin_realloc_array(void *block, size_t count, size_t size)
{
    if (size && count > SIZE_MAX / size)
        return NULL;
    return fin_realloc(block, count * size);
}

void fin_free(void *block)
{
    if (!block)
        return;
    __atomic_fetch_sub(&alloc_live, 1, __ATOMIC_RELAXED);
    free(block);
}

char *fin_strdup(const char *text)
{
    if (!text)
        return NULL;
    size_t length = strlen(text);
    char *copy = fin_malloc(length + 1);
    if (copy)
        memcpy(copy, text, length + 1);
    return copy;
}
