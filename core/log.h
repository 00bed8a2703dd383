/* log.h: status codes, error messages, logging and the one allocation layer.
 *
 * Every library function returns an int status (FIN_OK = 0).  The place that
 * detects a failure reports it once, with fin_error(), naming the file and the
 * place (line, record, key); callers only propagate the status with FIN_CALL
 * (return at once) or FIN_TRY (jump to the function's single cleanup: label).
 * With -v the propagation path (file:line:function) is printed as well.
 *
 * Messages have the form
 *     finesse-loft: error: annulus.mrk.json: control point 12: position is NaN
 *
 * All heap memory goes through fin_malloc/fin_calloc/fin_realloc/fin_free, so
 * that tests can make the n-th allocation fail (fin_alloc_fail_after) and check
 * that every path cleans up (the CHOLMOD / SQLite torture-test idea).
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#ifndef FIN_LOG_H
#define FIN_LOG_H

#include <stddef.h>

/** Status codes returned by every library function. */
enum fin_status {
    FIN_OK = 0,
    FIN_ERR_USAGE,       /**< bad command line or settings */
    FIN_ERR_IO,          /**< a file could not be opened, read or written */
    FIN_ERR_FORMAT,      /**< a file's content is malformed */
    FIN_ERR_INPUT,       /**< well-formed input with invalid values (NaN, bad index, ...) */
    FIN_ERR_MEMORY,      /**< an allocation failed */
    FIN_ERR_NUMERIC,     /**< a numerical failure: NaN, overflow, singular matrix */
    FIN_ERR_CONVERGENCE, /**< an iteration did not converge */
    FIN_ERR_INTERNAL     /**< a bug: an invariant does not hold */
};

/** Verbosity levels for fin_log_set_verbosity(). */
enum fin_verbosity {
    FIN_QUIET = -1,  /**< errors only */
    FIN_NORMAL = 0,  /**< errors, warnings, info and progress */
    FIN_VERBOSE = 1, /**< plus details and error propagation traces */
    FIN_DEBUG = 2    /**< everything */
};

/** Set the program name that prefixes every message ("finesse-loft"). */
void fin_log_init(const char *program);
/** Set the verbosity (FIN_QUIET .. FIN_DEBUG). */
void fin_log_set_verbosity(int level);
int fin_log_verbosity(void);
/**
 * When on, errors are only stored (fin_last_error) and warnings dropped, not
 * printed (progress, info and verbose lines still print): for tests,
 * and around a call whose failure the caller handles (a factorization that
 * fails cuts the Newton step: the run goes on, so nothing is printed as an
 * error).  Returns the previous setting, so that captures nest:
 *     int was = fin_log_capture(1); ...; fin_log_capture(was);
 */
int fin_log_capture(int on);

/**
 * Report an error once and return @p status, so that a detecting site reads
 *     return fin_error(FIN_ERR_FORMAT, "%s: line %d: expected 3 coordinates", path, line);
 * The message (without the "program: error: " prefix) is kept for fin_last_error().
 */
int fin_error(int status, const char *format, ...) __attribute__((format(printf, 2, 3)));
void fin_warning(const char *format, ...) __attribute__((format(printf, 1, 2)));
/** Normal-level information (suppressed by -q). */
void fin_info(const char *format, ...) __attribute__((format(printf, 1, 2)));
/** Details, shown with -v. */
void fin_verbose(const char *format, ...) __attribute__((format(printf, 1, 2)));
/** Progress line on long work (step counters, residuals); suppressed by -q. */
void fin_progress(const char *format, ...) __attribute__((format(printf, 1, 2)));

/** The last message given to fin_error() ("" if none); for tests and summaries. */
const char *fin_last_error(void);
/** Forget the last error. */
void fin_clear_error(void);
/** Short name of a status code ("format error", ...). */
const char *fin_status_name(int status);
/** Print one propagation trace line at -v; used by FIN_CALL and FIN_TRY. */
void fin_log_trace(const char *file, int line, const char *function, int status);

/** Propagate a failing status to the caller. */
#define FIN_CALL(expr)                                                  \
    do {                                                                \
        int fin_call_status_ = (expr);                                  \
        if (fin_call_status_ != FIN_OK) {                               \
            fin_log_trace(__FILE__, __LINE__, __func__, fin_call_status_); \
            return fin_call_status_;                                    \
        }                                                               \
    } while (0)

/** In a function with `int status` and a `cleanup:` label: jump there on failure. */
#define FIN_TRY(expr)                                                   \
    do {                                                                \
        status = (expr);                                                \
        if (status != FIN_OK) {                                         \
            fin_log_trace(__FILE__, __LINE__, __func__, status);        \
            goto cleanup;                                               \
        }                                                               \
    } while (0)

/* --- the allocation layer ------------------------------------------------ */

/** malloc that can be made to fail by fin_alloc_fail_after(); NULL on failure. */
void *fin_malloc(size_t size);
/** calloc(count, size) with overflow check; NULL on failure. */
void *fin_calloc(size_t count, size_t size);
/** realloc; NULL on failure (the old block stays valid). */
void *fin_realloc(void *block, size_t size);
/** reallocarray-style growth with overflow check. */
void *fin_realloc_array(void *block, size_t count, size_t size);
void fin_free(void *block);
/** strdup through the layer. */
char *fin_strdup(const char *text);
/**
 * Make the allocation after the next @p n succeed-calls fail (n = 0: the next
 * one fails); persistent = 1 makes every later one fail too. n < 0 disarms.
 */
void fin_alloc_fail_after(long n, int persistent);
/**
 * Keep freed blocks up to @p largest bytes in the process heap instead of
 * handing them back to the kernel (glibc mallopt M_MMAP_THRESHOLD and
 * M_TRIM_THRESHOLD).  For stages that allocate and free the same large
 * workspaces over and over (a sparse factorization per Newton iteration, a
 * draw buffer per figure): glibc would otherwise map each anew and fault it
 * in page by page.  Returns 0 if the allocator refused the setting.
 */
int fin_alloc_keep_freed_memory(size_t largest);
/** Number of live blocks allocated through the layer (leak checks in tests). */
long fin_alloc_live_blocks(void);

#endif /* FIN_LOG_H */
