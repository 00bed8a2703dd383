/* inputs.c: file lists, curves from markups, commissure pools (see inputs.h).
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#include "inputs.h"

#include "log.h"
#include "markups.h"

#include <errno.h>
#include <math.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

void fin_file_list_clear(fin_file_list *list)
{
    for (size_t i = 0; i < list->count; i++)
        fin_free(list->names[i]);
    list->count = 0;
}

int fin_file_list_add(fin_file_list *list, const char *name)
{
    if (list->count >= FIN_MAX_FILES)
        return fin_error(FIN_ERR_USAGE, "more than %d files for one input", FIN_MAX_FILES);
    list->names[list->count] = fin_strdup(name);
    if (!list->names[list->count])
        return fin_error(FIN_ERR_MEMORY, "out of memory for a file name");
    list->count++;
    return FIN_OK;
}

int fin_config_file_list(const fin_config *config, const char *section, const char *key,
                         fin_file_list *list)
{
    const char *text = fin_config_string(config, section, key);
    const char *base = fin_config_path(config);
    const char *slash = strrchr(base, '/');
    size_t folder = slash ? (size_t)(slash - base) + 1 : 0;
    while (*text) {
        while (*text == ' ' || *text == '\t' || *text == ',')
            text++;
        const char *end = text;
        while (*end && *end != ',')
            end++;
        const char *last = end;
        while (last > text && (last[-1] == ' ' || last[-1] == '\t'))
            last--;
        size_t len = (size_t)(last - text);
        if (len > 0) {
            size_t pre = text[0] == '/' ? 0 : folder;
            char *name = fin_malloc(pre + len + 1);
            if (!name)
                return fin_error(FIN_ERR_MEMORY, "out of memory for a file name");
            memcpy(name, base, pre);
            memcpy(name + pre, text, len);
            name[pre + len] = '\0';
            int status = fin_file_list_add(list, name);
            fin_free(name);
            FIN_CALL(status);
        }
        text = end;
    }
    return FIN_OK;
}

int fin_curve_read(const char *path, int need_closed, const char *what, fin_curve **out,
                   int *closed_out)
{
    return fin_curve_read_checked(path, need_closed, 1, what, out, closed_out);
}

int fin_curve_read_checked(const char *path, int need_closed, int check_simple, const char *what,
                           fin_curve **out, int *closed_out)
{
    int status = FIN_OK;
    fin_markup *markup = NULL;
    *out = NULL;
    FIN_TRY(fin_markup_read(path, 0, &markup));
    if (markup->type == FIN_MARKUP_POINT_LIST)
        FIN_TRY(fin_error(FIN_ERR_INPUT, "%s: the %s must be a curve, not a point list", path, what));
    int closed = markup->type == FIN_MARKUP_CLOSED_CURVE;
    if (need_closed == 1 && !closed)
        FIN_TRY(fin_error(FIN_ERR_INPUT,
                          "%s: the %s is an open Curve; a closed curve (ClosedCurve) is needed here",
                          path, what));
    if (need_closed == 0 && closed)
        FIN_TRY(fin_error(FIN_ERR_INPUT, "%s: the %s is a ClosedCurve; an open Curve is needed here",
                          path, what));
    FIN_TRY(fin_curve_create(markup->points, markup->n_points, closed, path, out));
    if (check_simple)
        FIN_TRY(fin_curve_check_simple(*out, path));
    if (closed_out)
        *closed_out = closed;
cleanup:
    if (status != FIN_OK)
        fin_curve_destroy(out);
    fin_markup_destroy(&markup);
    return status;
}

void fin_point_pool_clear(fin_point_pool *pool)
{
    for (size_t i = 0; i < pool->count; i++)
        fin_free(pool->labels[i]);
    fin_free(pool->labels);
    fin_free(pool->points);
    fin_free(pool->sources);
    memset(pool, 0, sizeof *pool);
}

int fin_point_pool_read(const fin_file_list *files, fin_point_pool *pool)
{
    for (size_t f = 0; f < files->count; f++) {
        fin_markup *m = NULL;
        FIN_CALL(fin_markup_read(files->names[f], 0, &m));
        size_t n = pool->count + m->n_points;
        double *pts = fin_realloc_array(pool->points, 3 * (n ? n : 1), sizeof *pts);
        if (pts)
            pool->points = pts;
        char **labels = fin_realloc_array(pool->labels, n ? n : 1, sizeof *labels);
        if (labels)
            pool->labels = labels;
        char **sources = fin_realloc_array(pool->sources, n ? n : 1, sizeof *sources);
        if (sources)
            pool->sources = sources;
        if (!pts || !labels || !sources) {
            fin_markup_destroy(&m);
            return fin_error(FIN_ERR_MEMORY, "out of memory for commissure points");
        }
        for (size_t i = 0; i < m->n_points; i++) {
            size_t k = pool->count;
            memcpy(pool->points + 3 * k, m->points + 3 * i, 3 * sizeof *pts);
            pool->labels[k] = fin_strdup(m->labels && m->labels[i] ? m->labels[i] : "");
            pool->sources[k] = files->names[f];
            if (!pool->labels[k]) {
                fin_markup_destroy(&m);
                return fin_error(FIN_ERR_MEMORY, "out of memory for commissure labels");
            }
            pool->count++;
        }
        fin_markup_destroy(&m);
    }
    return FIN_OK;
}

int fin_point_pool_assign(const fin_point_pool *pool, const fin_curve *annulus,
                          const fin_curve *free_edge, double tolerance, double **s_annulus,
                          const char ***labels_annulus, size_t *n_annulus, double **s_free,
                          const char ***labels_free, size_t *n_free)
{
    size_t n = pool->count ? pool->count : 1;
    *s_annulus = fin_malloc(n * sizeof **s_annulus);
    *s_free = fin_malloc(n * sizeof **s_free);
    *labels_annulus = fin_malloc(n * sizeof **labels_annulus);
    *labels_free = fin_malloc(n * sizeof **labels_free);
    *n_annulus = *n_free = 0;
    if (!*s_annulus || !*s_free || !*labels_annulus || !*labels_free)
        return fin_error(FIN_ERR_MEMORY, "out of memory for commissures");
    for (size_t i = 0; i < pool->count; i++) {
        const double *p = pool->points + 3 * i;
        double sa = 0, da = 0, sf = 0, df = HUGE_VAL;
        fin_curve_project(annulus, p, &sa, &da, NULL);
        if (free_edge)
            fin_curve_project(free_edge, p, &sf, &df, NULL);
        double d = da < df ? da : df;
        if (!(d <= tolerance)) {
            const char *label = pool->labels[i];
            return fin_error(FIN_ERR_INPUT,
                             "%s: commissure point %s%s%s is %.3f mm from the %s (tolerance %.3f mm)",
                             pool->sources[i], label[0] ? "\"" : "", label[0] ? label : "?",
                             label[0] ? "\"" : "", d, free_edge ? "nearer curve" : "annulus curve",
                             tolerance);
        }
        if (da <= df) {
            (*s_annulus)[*n_annulus] = sa;
            (*labels_annulus)[(*n_annulus)++] = pool->labels[i];
        } else {
            (*s_free)[*n_free] = sf;
            (*labels_free)[(*n_free)++] = pool->labels[i];
        }
    }
    if (free_edge && *n_annulus != *n_free)
        return fin_error(FIN_ERR_INPUT,
                         "%zu commissure points lie on the annulus but %zu on the free edge (each "
                         "commissure needs one on each curve)",
                         *n_annulus, *n_free);
    return FIN_OK;
}

int fin_make_folder(const char *path)
{
    struct stat st;
    if (stat(path, &st) == 0) {
        if (S_ISDIR(st.st_mode))
            return FIN_OK;
        return fin_error(FIN_ERR_IO, "%s: exists and is not a folder", path);
    }
    if (mkdir(path, 0777) != 0 && errno != EEXIST)
        return fin_error(FIN_ERR_IO, "%s: cannot create the folder: %s", path, strerror(errno));
    return FIN_OK;
}

double fin_wall_seconds(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}
