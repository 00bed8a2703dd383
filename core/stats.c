/* stats.c: summary statistics (quantiles by linear interpolation, numpy's
 * default) and region masks; see stats.h for the definitions.
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#include "stats.h"

#include "log.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static int compare_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static int compare_int(const void *a, const void *b)
{
    int x = *(const int *)a, y = *(const int *)b;
    return (x > y) - (x < y);
}

double fin_stats_quantile_sorted(const double *sorted, size_t n, double q)
{
    if (n == 0)
        return 0;
    if (q <= 0)
        return sorted[0];
    if (q >= 1)
        return sorted[n - 1];
    double h = (double)(n - 1) * q;
    size_t lo = (size_t)floor(h);
    if (lo + 1 >= n)
        return sorted[n - 1];
    double f = h - (double)lo;
    return sorted[lo] + f * (sorted[lo + 1] - sorted[lo]);
}

static int compute(const double *values, size_t n, const unsigned char *select, int absolute,
                   fin_stats *out)
{
    memset(out, 0, sizeof *out);
    size_t count = 0;
    for (size_t i = 0; i < n; i++) {
        if (select && !select[i])
            continue;
        if (!isfinite(values[i]))
            return fin_error(FIN_ERR_NUMERIC, "statistics: value %zu is not finite", i);
        count++;
    }
    if (count == 0)
        return FIN_OK;
    double *sorted = fin_malloc(count * sizeof *sorted);
    if (!sorted)
        return fin_error(FIN_ERR_MEMORY, "out of memory sorting %zu values", count);
    size_t j = 0;
    double sum = 0;
    for (size_t i = 0; i < n; i++)
        if (!select || select[i]) {
            double v = absolute ? fabs(values[i]) : values[i];
            sorted[j++] = v;
            sum += v;
        }
    qsort(sorted, count, sizeof *sorted, compare_double);
    out->count = count;
    out->min = sorted[0];
    out->max = sorted[count - 1];
    out->mean = sum / (double)count;
    out->q25 = fin_stats_quantile_sorted(sorted, count, 0.25);
    out->median = fin_stats_quantile_sorted(sorted, count, 0.5);
    out->q75 = fin_stats_quantile_sorted(sorted, count, 0.75);
    out->p95 = fin_stats_quantile_sorted(sorted, count, 0.95);
    fin_free(sorted);
    return FIN_OK;
}

int fin_stats_compute(const double *values, size_t n, const unsigned char *select, fin_stats *out)
{
    return compute(values, n, select, 0, out);
}

int fin_stats_compute_abs(const double *values, size_t n, const unsigned char *select,
                          fin_stats *out)
{
    return compute(values, n, select, 1, out);
}

double fin_stats_fraction_within(const double *values, size_t n, const unsigned char *select,
                                 double limit)
{
    size_t count = 0, within = 0;
    for (size_t i = 0; i < n; i++)
        if (!select || select[i]) {
            count++;
            within += fabs(values[i]) <= limit;
        }
    return count ? (double)within / (double)count : 0.0;
}

json_t *fin_stats_json(const fin_stats *s)
{
    json_t *o = json_object();
    if (!o)
        return NULL;
    int bad = json_object_set_new(o, "count", json_integer((json_int_t)s->count));
    bad |= json_object_set_new(o, "min", json_real(s->min));
    bad |= json_object_set_new(o, "q25", json_real(s->q25));
    bad |= json_object_set_new(o, "median", json_real(s->median));
    bad |= json_object_set_new(o, "q75", json_real(s->q75));
    bad |= json_object_set_new(o, "p95", json_real(s->p95));
    bad |= json_object_set_new(o, "max", json_real(s->max));
    bad |= json_object_set_new(o, "mean", json_real(s->mean));
    if (bad) {
        json_decref(o);
        return NULL;
    }
    return o;
}

int fin_stats_region_nodes(const fin_mesh *mesh, const fin_array *tag, int value,
                           enum fin_region_rule rule, unsigned char *mask)
{
    if (tag->type != FIN_ARRAY_INT || tag->tuples != mesh->n_cells)
        return fin_error(FIN_ERR_INPUT, "region array \"%s\": not an int cell array of %zu cells",
                         tag->name, mesh->n_cells);
    /* any: 1 if some cell matches; all: start 1 for nodes with cells, clear on a miss */
    unsigned char *seen = NULL;
    if (rule == FIN_REGION_ALL) {
        seen = fin_calloc(mesh->n_points ? mesh->n_points : 1, 1);
        if (!seen)
            return fin_error(FIN_ERR_MEMORY, "out of memory for a region mask");
    }
    for (size_t i = 0; i < mesh->n_points; i++)
        mask[i] = rule == FIN_REGION_ALL ? 1 : 0;
    for (size_t c = 0; c < mesh->n_cells; c++) {
        int in = tag->ints[(size_t)tag->components * c] == value;
        const int64_t *ids = fin_mesh_cell_points(mesh, c);
        for (size_t k = 0; k < fin_mesh_cell_size(mesh, c); k++) {
            size_t p = (size_t)ids[k];
            if (rule == FIN_REGION_ANY) {
                if (in)
                    mask[p] = 1;
            } else {
                seen[p] = 1;
                if (!in)
                    mask[p] = 0;
            }
        }
    }
    if (seen)
        for (size_t i = 0; i < mesh->n_points; i++)
            mask[i] = (unsigned char)(mask[i] && seen[i]);
    fin_free(seen);
    return FIN_OK;
}

int fin_stats_tag_values(const fin_array *tag, int **values, size_t *count)
{
    *values = NULL;
    *count = 0;
    if (tag->type != FIN_ARRAY_INT || tag->tuples == 0)
        return FIN_OK;
    int *v = fin_malloc(tag->tuples * sizeof *v);
    if (!v)
        return fin_error(FIN_ERR_MEMORY, "out of memory listing tag values");
    size_t n = 0;
    for (size_t i = 0; i < tag->tuples; i++)
        if (tag->ints[(size_t)tag->components * i] != 0)
            v[n++] = tag->ints[(size_t)tag->components * i];
    qsort(v, n, sizeof *v, compare_int);
    size_t m = 0;
    for (size_t i = 0; i < n; i++)
        if (m == 0 || v[m - 1] != v[i])
            v[m++] = v[i];
    if (m == 0) {
        fin_free(v);
        return FIN_OK;
    }
    *values = v;
    *count = m;
    return FIN_OK;
}
