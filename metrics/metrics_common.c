/* metrics_common.c: clocks, region lists, JSON summaries, the shared
 * options and the all-or-nothing output writing of the metric stages
 * (metrics_common.h).
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#include "metrics_common.h"

#include "log.h"
#include "surface_io.h"

#include <stdio.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

double fin_metrics_seconds(void)
{
    struct timespec now;
    clock_gettime(CLOCK_MONOTONIC, &now);
    return (double)now.tv_sec + 1e-9 * (double)now.tv_nsec;
}

void fin_metrics_regions_free(fin_metrics_region **regions, size_t count)
{
    if (!regions || !*regions)
        return;
    for (size_t i = 0; i < count; i++)
        fin_free((*regions)[i].cells);
    fin_free(*regions);
    *regions = NULL;
}

/* Append a region of the cells where tag == value (value 0: any non-zero); skips empty ones. */
static int add_region(const fin_mesh *mesh, const int *tag, int components, int value, const char *name,
                      fin_metrics_region **list, size_t *count)
{
    unsigned char *cells = fin_calloc(mesh->n_cells ? mesh->n_cells : 1, 1);
    if (!cells)
        return fin_error(FIN_ERR_MEMORY, "out of memory for region %s", name);
    size_t n = 0;
    for (size_t c = 0; c < mesh->n_cells; c++) {
        int v = tag[(size_t)components * c];
        cells[c] = (unsigned char)(value ? v == value : v != 0);
        n += cells[c];
    }
    if (n == 0) {
        fin_free(cells);
        return FIN_OK;
    }
    fin_metrics_region *grown = fin_realloc_array(*list, *count + 1, sizeof **list);
    if (!grown) {
        fin_free(cells);
        return fin_error(FIN_ERR_MEMORY, "out of memory for region %s", name);
    }
    *list = grown;
    snprintf(grown[*count].name, sizeof grown[*count].name, "%s", name);
    grown[*count].cells = cells;
    (*count)++;
    return FIN_OK;
}

/*
 * Tag values of cell array @p name, or of the cell set @p name as 0/1 (an
 * owned copy in *scratch); *tag = NULL when there is neither.
 */
static int find_tag(const fin_mesh *mesh, const char *name, const int **tag, int *components, int **scratch)
{
    *scratch = NULL;
    *tag = NULL;
    fin_array *a = fin_mesh_cell_array(mesh, name);
    if (a && a->type == FIN_ARRAY_INT) {
        *components = a->components;
        *tag = a->ints;
        return FIN_OK;
    }
    fin_set *set = fin_mesh_cell_set(mesh, name);
    if (!set)
        return FIN_OK;
    int *t = fin_calloc(mesh->n_cells ? mesh->n_cells : 1, sizeof *t);
    if (!t)
        return fin_error(FIN_ERR_MEMORY, "out of memory for region %s", name);
    for (size_t i = 0; i < set->count; i++)
        if (set->ids[i] >= 0 && (size_t)set->ids[i] < mesh->n_cells)
            t[set->ids[i]] = 1;
    *components = 1;
    *scratch = t;
    *tag = t;
    return FIN_OK;
}

int fin_metrics_regions(const fin_mesh *mesh, fin_metrics_region **regions, size_t *count)
{
    int status = FIN_OK;
    fin_metrics_region *list = NULL;
    size_t n = 0;
    int *scratch = NULL;
    int *ids = NULL;
    int components = 1;
    const int *leaflet = NULL;
    FIN_TRY(find_tag(mesh, "leaflet", &leaflet, &components, &scratch));
    if (leaflet) {
        fin_array view = {.name = (char *)"leaflet", .type = FIN_ARRAY_INT, .components = components,
                          .tuples = mesh->n_cells, .ints = (int *)leaflet};
        size_t n_ids = 0;
        FIN_TRY(fin_stats_tag_values(&view, &ids, &n_ids));
        for (size_t k = 0; k < n_ids; k++) {
            char name[64];
            snprintf(name, sizeof name, "leaflet_%d", ids[k]);
            FIN_TRY(add_region(mesh, leaflet, components, ids[k], name, &list, &n));
        }
    }
    static const char *flags[] = {"belly", "commissure", "coaptation"};
    for (size_t f = 0; f < 3; f++) {
        fin_free(scratch);
        scratch = NULL;
        const int *tag = NULL;
        FIN_TRY(find_tag(mesh, flags[f], &tag, &components, &scratch));
        if (tag)
            FIN_TRY(add_region(mesh, tag, components, 0, flags[f], &list, &n));
    }
    *regions = list;
    *count = n;
    list = NULL;
cleanup:
    fin_free(scratch);
    fin_free(ids);
    fin_metrics_regions_free(&list, n);
    return status;
}

void fin_metrics_region_nodes(const fin_mesh *mesh, const fin_metrics_region *region,
                              enum fin_region_rule rule, unsigned char *mask)
{
    for (size_t i = 0; i < mesh->n_points; i++)
        mask[i] = 0;
    /* all: count cells around each node (in the region and in total) via two passes */
    if (rule == FIN_REGION_ANY) {
        for (size_t c = 0; c < mesh->n_cells; c++)
            if (region->cells[c]) {
                const int64_t *ids = fin_mesh_cell_points(mesh, c);
                for (size_t k = 0; k < fin_mesh_cell_size(mesh, c); k++)
                    mask[ids[k]] = 1;
            }
        return;
    }
    for (size_t c = 0; c < mesh->n_cells; c++) {
        const int64_t *ids = fin_mesh_cell_points(mesh, c);
        for (size_t k = 0; k < fin_mesh_cell_size(mesh, c); k++)
            mask[ids[k]] = 1;
    }
    for (size_t c = 0; c < mesh->n_cells; c++)
        if (!region->cells[c]) {
            const int64_t *ids = fin_mesh_cell_points(mesh, c);
            for (size_t k = 0; k < fin_mesh_cell_size(mesh, c); k++)
                mask[ids[k]] = 0;
        }
}

int fin_metrics_json_prepare(const json_t *summary, const char *path, fin_atomic_file *file)
{
    memset(file, 0, sizeof *file);
    FIN_CALL(fin_atomic_open(path, file));
    if (json_dumpf(summary, file->stream, JSON_INDENT(2) | JSON_PRESERVE_ORDER | JSON_REAL_PRECISION(17)) != 0 ||
        fputc('\n', file->stream) == EOF) {
        fin_atomic_abort(file);
        return fin_error(FIN_ERR_IO, "%s: cannot write the JSON summary", path);
    }
    return FIN_OK;
}

int fin_metrics_add_stats(json_t *parent, const char *key, const double *values, size_t n,
                          const unsigned char *select)
{
    fin_stats s;
    FIN_CALL(fin_stats_compute(values, n, select, &s));
    json_t *j = fin_stats_json(&s);
    if (!j || json_object_set_new(parent, key, j) != 0)
        return fin_error(FIN_ERR_MEMORY, "out of memory building the JSON summary");
    return FIN_OK;
}

int fin_metrics_option(fin_cli *cli, const char *arg, const char **output, const char **json,
                       enum fin_region_rule *rule)
{
    if (strcmp(arg, "-o") == 0 || strcmp(arg, "--output") == 0)
        fin_cli_value(cli, output, ": expected a file name");
    else if (strcmp(arg, "--json") == 0)
        fin_cli_value(cli, json, ": expected a file name");
    else if (strcmp(arg, "--region-rule") == 0)
        fin_metrics_option_region_rule(cli, rule);
    else
        return 0;
    return 1;
}

void fin_metrics_option_region_rule(fin_cli *cli, enum fin_region_rule *rule)
{
    const char *value = fin_cli_next(cli);
    if (!value)
        value = "";
    if (strcmp(value, "any") == 0)
        *rule = FIN_REGION_ANY;
    else if (strcmp(value, "all") == 0)
        *rule = FIN_REGION_ALL;
    else
        fin_cli_error(cli, "--region-rule: expected any or all, got \"%s\"", value);
}

const char *fin_metrics_region_rule_name(enum fin_region_rule rule)
{
    return rule == FIN_REGION_ALL ? "all" : "any";
}

void fin_metrics_check_output(fin_cli *cli, const char *path, const char *why)
{
    if (!path) {
        fin_cli_error(cli, "-o OUT.vtkhdf is required");
        return;
    }
    const char *ext = fin_path_extension(path);
    if (strcmp(ext, ".vtkhdf") != 0 && strcmp(ext, ".hdf") != 0 && strcmp(ext, ".vtk") != 0)
        fin_cli_error(cli, "%s: OUT must be .vtkhdf, .hdf or .vtk (%s)", path, why);
}

int fin_metrics_write(fin_mesh *out, const char *stage, const json_t *summary, const char *const *omit,
                      const char *mesh_path, const char *json_path)
{
    int status = FIN_OK;
    fin_atomic_file json_file;
    memset(&json_file, 0, sizeof json_file);
    int mesh_written = 0;
    json_t *record = json_deep_copy(summary);
    for (; omit && *omit; omit++)
        json_object_del(record, *omit);
    FIN_TRY(fin_mesh_set_metadata(out, stage, record));
    if (json_path)
        FIN_TRY(fin_metrics_json_prepare(summary, json_path, &json_file));
    FIN_TRY(fin_mesh_write(out, mesh_path, FIN_SPACE_LPS));
    mesh_written = 1;
    if (json_path)
        FIN_TRY(fin_atomic_commit(&json_file));
cleanup:
    if (status != FIN_OK) {
        fin_atomic_abort(&json_file);
        if (mesh_written)
            unlink(mesh_path);
    }
    return status;
}
