/* stats.h: summary statistics over a selection of values, and region masks.
 *
 * Quantiles use linear interpolation between order statistics (numpy's
 * default, "linear", Hyndman & Fan 1996 definition 7): for the sorted values
 * x_0 <= ... <= x_{n-1} and 0 <= q <= 1, h = (n - 1) q and
 *     Q(q) = x_floor(h) + (h - floor(h)) (x_floor(h)+1 - x_floor(h)).
 * median = Q(0.5), q25 = Q(0.25), q75 = Q(0.75), p95 = Q(0.95).
 *
 * Regions: cell tag arrays (int) name regions of a surface, either 0/1 flags
 * ("belly", "commissure", "coaptation") or ids ("leaflet": 1, 2, ...).  For
 * node-wise quantities a node belongs to a region when ANY cell around it
 * does (FIN_REGION_ANY: nodes on a region's border count for both sides, so
 * a region one cell wide still has nodes) or, on request, when ALL its cells
 * do (FIN_REGION_ALL: interior nodes only).
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#ifndef FIN_STATS_H
#define FIN_STATS_H

#include "mesh.h"

#include <jansson.h>
#include <stddef.h>

/** Summary of a selection; every field is 0 when count == 0. */
typedef struct fin_stats {
    size_t count;
    double min, q25, median, q75, p95, max, mean;
} fin_stats;

/** Rule mapping cell regions to nodes. */
enum fin_region_rule {
    FIN_REGION_ANY = 0, /**< a node is in the region if any of its cells is */
    FIN_REGION_ALL = 1  /**< a node is in the region if all of its cells are (and it has one) */
};

/** Quantile Q(q) of @p n sorted values (definition above); 0 for n == 0. */
double fin_stats_quantile_sorted(const double *sorted, size_t n, double q);

/**
 * Statistics of values[i] for which select[i] != 0 (@p select NULL: all n).
 * A selected non-finite value is FIN_ERR_NUMERIC naming its index.
 */
int fin_stats_compute(const double *values, size_t n, const unsigned char *select, fin_stats *out);

/** The same for |values[i]|. */
int fin_stats_compute_abs(const double *values, size_t n, const unsigned char *select,
                          fin_stats *out);

/** Fraction of the selected values with |value| <= @p limit (0 when none selected). */
double fin_stats_fraction_within(const double *values, size_t n, const unsigned char *select,
                                 double limit);

/**
 * JSON object {"count", "min", "q25", "median", "q75", "p95", "max", "mean"}
 * (new reference; NULL on allocation failure).
 */
json_t *fin_stats_json(const fin_stats *stats);

/**
 * Node mask of a cell region: @p mask (n_points values) set to 1 for the
 * nodes of cells whose tag equals @p value (tag arrays with one component),
 * under @p rule.  @p tag must be an int cell array of @p mesh.
 */
int fin_stats_region_nodes(const fin_mesh *mesh, const fin_array *tag, int value,
                           enum fin_region_rule rule, unsigned char *mask);

/**
 * Distinct non-zero values of an int tag array, ascending (@p values: fin_free it;
 * NULL when there are none).
 */
int fin_stats_tag_values(const fin_array *tag, int **values, size_t *count);

#endif /* FIN_STATS_H */
