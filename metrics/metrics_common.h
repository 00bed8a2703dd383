/* metrics_common.h: what finesse-bldm and finesse-strain share: clocks,
 * atomic JSON summaries, region lists from tag arrays.
 *
 * Regions: the cell arrays (or, when absent, the cell sets) named "leaflet"
 * (one region per non-zero id, named "leaflet_<id>"), "belly",
 * "commissure" and "coaptation" (cells with a non-zero value).
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#ifndef FIN_METRICS_COMMON_H
#define FIN_METRICS_COMMON_H

#include "fileio.h"
#include "mesh.h"
#include "stats.h"

#include <jansson.h>

/** Monotonic clock (s). */
double fin_metrics_seconds(void);

/** One region: a name and a cell mask (n_cells values). */
typedef struct fin_metrics_region {
    char name[64];
    unsigned char *cells;
} fin_metrics_region;

/**
 * The regions of @p mesh (list above), in the order leaflet ids ascending,
 * belly, commissure, coaptation; regions without cells are left out.
 * Free with fin_metrics_regions_free.
 */
int fin_metrics_regions(const fin_mesh *mesh, fin_metrics_region **regions, size_t *count);
/** Free a region list of @p count entries; accepts NULL; sets *regions = NULL. */
void fin_metrics_regions_free(fin_metrics_region **regions, size_t count);

/** Node mask of a region's cells under @p rule (mask: n_points values). */
void fin_metrics_region_nodes(const fin_mesh *mesh, const fin_metrics_region *region,
                              enum fin_region_rule rule, unsigned char *mask);

/**
 * Write @p summary (pretty, keys in insertion order, real numbers with 17
 * significant digits) to the temporary file of @p file (fin_atomic_open on
 * @p path); the caller commits it once every other output is in place.
 */
int fin_metrics_json_prepare(const json_t *summary, const char *path, fin_atomic_file *file);

/**
 * stats as JSON and added to @p parent under @p key; values restricted to
 * @p select (may be NULL).
 */
int fin_metrics_add_stats(json_t *parent, const char *key, const double *values, size_t n,
                          const unsigned char *select);

#endif /* FIN_METRICS_COMMON_H */
