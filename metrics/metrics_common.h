/* metrics_common.h: what finesse-bldm and finesse-strain share: clocks,
 * atomic JSON summaries, region lists from tag arrays, the options both
 * have (--region-rule, -o OUT) and the writing of their outputs.
 *
 * Regions: the cell arrays (or, when absent, the cell sets) named "leaflet"
 * (one region per non-zero id, named "leaflet_<id>"), "belly",
 * "commissure" and "coaptation" (cells with a non-zero value).
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#ifndef FIN_METRICS_COMMON_H
#define FIN_METRICS_COMMON_H

#include "cli.h"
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

/**
 * The options both metric stages have: -o/--output OUT and --json SUMMARY
 * (a missing value: "OPTION: expected a file name") and --region-rule
 * (fin_metrics_option_region_rule).  Returns 1 when @p arg was one of
 * them (handled), else 0.
 */
int fin_metrics_option(fin_cli *cli, const char *arg, const char **output, const char **json,
                       enum fin_region_rule *rule);

/**
 * --region-rule: takes the option's value from @p cli (none: "") and sets
 * @p rule from "any" or "all"; anything else is reported as
 * "--region-rule: expected any or all, got \"VALUE\"" and counted.
 */
void fin_metrics_option_region_rule(fin_cli *cli, enum fin_region_rule *rule);

/** "all" or "any". */
const char *fin_metrics_region_rule_name(enum fin_region_rule rule);

/**
 * Check -o OUT after parsing: reports "-o OUT.vtkhdf is required" when
 * @p path is NULL, or "PATH: OUT must be .vtkhdf, .hdf or .vtk (@p why)"
 * for another extension (why: which arrays need it).
 */
void fin_metrics_check_output(fin_cli *cli, const char *path, const char *why);

/**
 * Write a metric stage's outputs, all or none: @p summary without its
 * members @p omit (NULL-terminated; e.g. the per-region statistics) goes
 * into @p out's metadata under @p stage; @p out is written to @p mesh_path
 * and, when @p json_path is not NULL, @p summary to @p json_path (prepared
 * before the mesh, committed after it).  On failure neither file is left.
 */
int fin_metrics_write(fin_mesh *out, const char *stage, const json_t *summary, const char *const *omit,
                      const char *mesh_path, const char *json_path);

#endif /* FIN_METRICS_COMMON_H */
