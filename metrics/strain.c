/* strain.c: finesse-strain, in-plane Green-Lagrange strain between a
 * reference and a deformed surface, optionally against a truth.
 *
 *     finesse-strain REFERENCE DEFORMED -o OUT.vtkhdf [--truth TRUTH]
 *                    [--json SUMMARY.json] [--region-rule any|all] [-v] [-q] [-h]
 *
 * DEFORMED is a stage result (points = reference X, point array
 * "displacement" u: the deformed state is X + u) or a plain surface.  When
 * REFERENCE is "-" or names the same file, the reference is DEFORMED's own
 * points (it must then have a displacement).  Otherwise REFERENCE's points
 * are the reference and DEFORMED's current positions (X + u, or its points)
 * the deformed state; both must have the same topology (point count, cell
 * count, connectivity), else it is an error.
 *
 * Strain (core/strain.h): per cell at the centre and at the 2x2 Gauss points
 * of quads, per node (area-weighted average of the cell-centre tensors in a
 * node tangent frame).  OUT: DEFORMED's mesh at the reference positions with
 * "displacement" = current - reference and the arrays of fin_strain_mesh
 * (cell and point E1, E2, area_ratio, E1_direction, E2_direction; cell
 * E1_gauss, E2_gauss), plus with a truth the point arrays E1_truth, E2_truth,
 * E1_error, E2_error (and the same cell arrays when the truth has our mesh).
 *
 * Truth: a stage result with a displacement (its strain is computed the same
 * way) or a file with point arrays E1 and E2 (a finesse-strain output
 * without displacement).  Same mesh: compared node by node (and cell by
 * cell).  Different mesh: each of our reference nodes is mapped to the
 * closest point of the truth's reference surface (BVH) and the truth's nodal
 * values are interpolated there with the triangle's barycentrics; the
 * mapping distances are reported.
 *
 * SUMMARY: E1, E2, area_ratio statistics over the cells (centre values),
 * the nodal ones under "nodes", per region under regions.<name>; with a
 * truth error.{median_abs, p95_abs, max_abs, mean_abs, within_0.03} of the
 * nodal E1 error (the paper's "within +-0.03" criterion as a fraction of the
 * nodes); "upstream_run" (wall time, steps, iterations, timings found in
 * DEFORMED's metadata) and "upstream" (that whole metadata object).
 *
 * Exit status: 0 done, 1 runtime failure, 2 usage.
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#include "bvh.h"
#include "cli.h"
#include "fileio.h"
#include "log.h"
#include "mesh.h"
#include "metrics_common.h"
#include "stats.h"
#include "strain.h"
#include "surface_io.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#define PROGRAM "finesse-strain"
#define WITHIN 0.03 /* the paper's strain agreement criterion (absolute strain) */

typedef struct strain_ctrl {
    const char *reference; /**< REFERENCE path or "-" */
    const char *deformed;  /**< DEFORMED path */
    struct {
        const char *path;
    } output;              /**< -o OUT */
    struct {
        const char *path;
    } truth;               /**< --truth TRUTH */
    struct {
        const char *path;
    } json;                /**< --json SUMMARY */
    struct {
        enum fin_region_rule rule;
    } region_rule;         /**< --region-rule any|all (nodal error per region) */
    int verbosity;
    int help;
} strain_ctrl;

static void usage(FILE *stream)
{
    fprintf(stream,
            "usage: " PROGRAM " REFERENCE DEFORMED -o OUT.vtkhdf [--truth TRUTH] [--json SUMMARY.json]\n"
            "                      [--region-rule any|all] [-v] [-q] [-h]\n"
            "\n"
            "First and second principal in-plane Green-Lagrange strain of DEFORMED against\n"
            "REFERENCE (same topology), per cell (centre, 2x2 Gauss points) and per node.\n"
            "  REFERENCE       a surface/mesh file, or \"-\" (or DEFORMED's name): DEFORMED is a\n"
            "                  stage result with points = reference and a \"displacement\" array\n"
            "  DEFORMED        .vtkhdf .hdf .vtk .vtp .stl .ply (X + displacement if present)\n"
            "  -o OUT          reference mesh with displacement, E1, E2, area_ratio, directions\n"
            "  --truth TRUTH   compare with a truth state (same mesh: node-wise; other mesh:\n"
            "                  mapped by closest point on the reference surface)\n"
            "  --json SUMMARY  statistics overall and per region, error vs truth, upstream run\n"
            "  --region-rule R a node is in a region if any (default) or all of its cells are\n"
            "  -v, --verbose more detail    -q, --quiet  errors only    -h, --help  this text\n"
            "Exit status: 0 done, 1 failure, 2 usage.\n");
}

static int parse(int argc, char **argv, strain_ctrl *ctrl)
{
    fin_cli cli;
    fin_cli_init(&cli, PROGRAM, argc, argv);
    for (const char *arg; (arg = fin_cli_next(&cli));) {
        if (fin_cli_standard(&cli, arg) ||
            fin_metrics_option(&cli, arg, &ctrl->output.path, &ctrl->json.path, &ctrl->region_rule.rule))
            continue;
        else if (strcmp(arg, "--truth") == 0)
            fin_cli_value(&cli, &ctrl->truth.path, ": expected a file name");
        else if (fin_cli_is_option(arg))
            fin_cli_unknown(&cli, arg);
        else
            fin_cli_positional(&cli, arg, 2, "REFERENCE and DEFORMED");
    }
    ctrl->help = cli.help;
    ctrl->verbosity = cli.verbosity;
    if (ctrl->help)
        return FIN_OK;
    fin_cli_require_positional(&cli, 2, "REFERENCE and DEFORMED");
    ctrl->reference = cli.positional[0];
    ctrl->deformed = cli.positional[1];
    fin_metrics_check_output(&cli, ctrl->output.path, "cell and point arrays are needed");
    return fin_cli_status(&cli);
}

static int same_topology(const fin_mesh *a, const fin_mesh *b)
{
    if (a->n_points != b->n_points || a->n_cells != b->n_cells)
        return 0;
    if (memcmp(a->offsets, b->offsets, (a->n_cells + 1) * sizeof *a->offsets) != 0)
        return 0;
    return memcmp(a->connectivity, b->connectivity, (size_t)a->offsets[a->n_cells] * sizeof *a->connectivity) == 0;
}

static int check_topology(const fin_mesh *a, const char *a_name, const fin_mesh *b, const char *b_name)
{
    if (a->n_points != b->n_points || a->n_cells != b->n_cells)
        return fin_error(FIN_ERR_INPUT, "%s and %s: mismatched topology (%zu points, %zu cells vs %zu points, %zu cells)",
                         a_name, b_name, a->n_points, a->n_cells, b->n_points, b->n_cells);
    for (size_t c = 0; c < a->n_cells; c++) {
        size_t n = fin_mesh_cell_size(a, c);
        if (n != fin_mesh_cell_size(b, c) ||
            memcmp(fin_mesh_cell_points(a, c), fin_mesh_cell_points(b, c), n * sizeof(int64_t)) != 0)
            return fin_error(FIN_ERR_INPUT, "%s and %s: mismatched topology: cell %zu has different points",
                             a_name, b_name, c);
    }
    return FIN_OK;
}

/* Copy the values under the first matching key of @p names from @p from into @p to as @p key. */
static int copy_first(json_t *to, const char *key, const json_t *from, const char *const *names)
{
    for (; *names; names++) {
        json_t *v = json_object_get(from, *names);
        if (v && (json_is_number(v) || json_is_object(v) || json_is_array(v))) {
            json_object_set_new(to, key, json_deep_copy(v));
            return 1;
        }
    }
    return 0;
}

/*
 * The upstream run's wall time, steps, iterations and timings: looked up in
 * metadata "enforce", then "forward", then the top level, then every other
 * object member in order; the first object that has any of them is used
 * (a wall time inside its "timings" object counts when it has none itself).
 */
static json_t *upstream_run(const json_t *metadata)
{
    static const char *const wall[] = {"wall_s", "wall_time_s", "wall_time", "run_time_s", NULL};
    static const char *const steps[] = {"steps", "n_steps", "time_steps", NULL};
    static const char *const iters[] = {"iterations", "newton_iterations", "total_iterations", NULL};
    static const char *const timings[] = {"timings", NULL};
    json_t *run = json_object();
    if (!run || !json_is_object(metadata))
        return run;
    const char *order[] = {"enforce", "forward", NULL};
    const json_t *candidates[64];
    const char *names[64];
    size_t n = 0;
    for (int k = 0; order[k]; k++) {
        json_t *v = json_object_get(metadata, order[k]);
        if (json_is_object(v))
            candidates[n] = v, names[n++] = order[k];
    }
    candidates[n] = metadata, names[n++] = "";
    const char *key;
    json_t *value;
    json_object_foreach((json_t *)metadata, key, value) {
        if (n < 64 && json_is_object(value) && strcmp(key, "enforce") != 0 && strcmp(key, "forward") != 0)
            candidates[n] = value, names[n++] = key;
    }
    for (size_t i = 0; i < n; i++) {
        int found = copy_first(run, "wall_s", candidates[i], wall);
        found |= copy_first(run, "steps", candidates[i], steps);
        found |= copy_first(run, "iterations", candidates[i], iters);
        found |= copy_first(run, "timings", candidates[i], timings);
        if (found) {
            json_t *t = json_object_get(run, "timings");
            if (!json_object_get(run, "wall_s") && json_is_object(t)) /* e.g. {"timings": {"wall_s": ...}} */
                copy_first(run, "wall_s", t, wall);
            json_object_set_new(run, "source", json_string(names[i][0] ? names[i] : "(top level)"));
            break;
        }
    }
    return run;
}

/* fin_strain_mesh, its error reported once with @p path in front. */
static int strain_named(fin_mesh *mesh, const double *current, const char *path)
{
    fin_log_capture(1);
    int status = fin_strain_mesh(mesh, current);
    fin_log_capture(0);
    if (status != FIN_OK) {
        char message[512];
        snprintf(message, sizeof message, "%s", fin_last_error());
        status = fin_error(status, "%s: %s", path, message);
    }
    return status;
}

/* Truth nodal E1, E2 (and cell E1, E2 when the truth has our mesh) at our nodes. */
typedef struct truth_values {
    double *node_E1, *node_E2;   /* n_points */
    double *cell_E1, *cell_E2;   /* n_cells, NULL when mapped */
    int same_mesh;
    double map_max, map_mean;    /* mapping distances (mm), 0 on the same mesh */
} truth_values;

static void truth_free(truth_values *t)
{
    fin_free(t->node_E1);
    fin_free(t->node_E2);
    fin_free(t->cell_E1);
    fin_free(t->cell_E2);
    memset(t, 0, sizeof *t);
}

static int truth_load(const char *path, const fin_mesh *ours, truth_values *out)
{
    int status = FIN_OK;
    fin_mesh *truth = NULL;
    double *x = NULL;
    int64_t *tri = NULL;
    size_t n_tri = 0;
    fin_bvh *bvh = NULL;
    memset(out, 0, sizeof *out);
    FIN_TRY(fin_mesh_read(path, &truth));
    if (fin_mesh_point_array(truth, "displacement")) {
        FIN_TRY(fin_mesh_current_points(truth, &x));
        FIN_TRY(strain_named(truth, x, path));
    }
    fin_array *tE1 = fin_mesh_point_array(truth, "E1"), *tE2 = fin_mesh_point_array(truth, "E2");
    if (!tE1 || !tE2 || tE1->type != FIN_ARRAY_REAL || tE2->type != FIN_ARRAY_REAL || tE1->components != 1 ||
        tE2->components != 1) {
        status = fin_error(FIN_ERR_INPUT, "%s: truth has neither a \"displacement\" nor real point arrays E1 and E2",
                           path);
        goto cleanup;
    }
    size_t np = ours->n_points;
    out->node_E1 = fin_malloc(np * sizeof(double));
    out->node_E2 = fin_malloc(np * sizeof(double));
    if (!out->node_E1 || !out->node_E2) {
        status = fin_error(FIN_ERR_MEMORY, "out of memory for truth values");
        goto cleanup;
    }
    if (same_topology(ours, truth)) {
        out->same_mesh = 1;
        memcpy(out->node_E1, tE1->reals, np * sizeof(double));
        memcpy(out->node_E2, tE2->reals, np * sizeof(double));
        fin_array *cE1 = fin_mesh_cell_array(truth, "E1"), *cE2 = fin_mesh_cell_array(truth, "E2");
        if (cE1 && cE2 && cE1->type == FIN_ARRAY_REAL && cE2->type == FIN_ARRAY_REAL && cE1->components == 1 &&
            cE2->components == 1) {
            out->cell_E1 = fin_malloc((ours->n_cells ? ours->n_cells : 1) * sizeof(double));
            out->cell_E2 = fin_malloc((ours->n_cells ? ours->n_cells : 1) * sizeof(double));
            if (!out->cell_E1 || !out->cell_E2) {
                status = fin_error(FIN_ERR_MEMORY, "out of memory for truth values");
                goto cleanup;
            }
            memcpy(out->cell_E1, cE1->reals, ours->n_cells * sizeof(double));
            memcpy(out->cell_E2, cE2->reals, ours->n_cells * sizeof(double));
        }
    } else {
        if (truth->n_cells == 0) {
            status = fin_error(FIN_ERR_INPUT, "%s: truth surface has no cells", path);
            goto cleanup;
        }
        FIN_TRY(fin_mesh_triangulate(truth, &tri, &n_tri, NULL));
        FIN_TRY(fin_bvh_create(truth->n_points, truth->points, n_tri, tri, &bvh));
        double sum = 0, worst = 0;
        for (size_t i = 0; i < np; i++) {
            fin_bvh_nearest hit;
            fin_bvh_nearest_point(bvh, ours->points + 3 * i, INFINITY, &hit);
            const int64_t *t = tri + 3 * hit.triangle;
            out->node_E1[i] = hit.bary[0] * tE1->reals[t[0]] + hit.bary[1] * tE1->reals[t[1]] +
                              hit.bary[2] * tE1->reals[t[2]];
            out->node_E2[i] = hit.bary[0] * tE2->reals[t[0]] + hit.bary[1] * tE2->reals[t[1]] +
                              hit.bary[2] * tE2->reals[t[2]];
            double d = sqrt(hit.distance2);
            sum += d;
            worst = d > worst ? d : worst;
        }
        out->map_max = worst;
        out->map_mean = np ? sum / (double)np : 0;
        fin_verbose("%s: other mesh (%zu nodes): mapped by closest point, distance mean %.3g mm, max %.3g mm",
                    path, truth->n_points, out->map_mean, out->map_max);
    }
cleanup:
    if (status != FIN_OK)
        truth_free(out);
    fin_bvh_destroy(&bvh);
    fin_free(tri);
    fin_free(x);
    fin_mesh_destroy(&truth);
    return status;
}

/* error = value - truth as a new point or cell array; returns the array. */
static int add_difference(fin_mesh *mesh, int cells, const char *name, const double *values, const double *truth,
                          size_t n, fin_array **out)
{
    fin_array *a;
    if (cells)
        FIN_CALL(fin_mesh_add_cell_array(mesh, name, FIN_ARRAY_REAL, 1, &a));
    else
        FIN_CALL(fin_mesh_add_point_array(mesh, name, FIN_ARRAY_REAL, 1, &a));
    for (size_t i = 0; i < n; i++)
        a->reals[i] = truth ? values[i] - truth[i] : values[i];
    if (out)
        *out = a;
    return FIN_OK;
}

static int error_json(json_t *parent, const double *error, size_t n, const unsigned char *select)
{
    fin_stats s;
    FIN_CALL(fin_stats_compute_abs(error, n, select, &s));
    json_t *e = json_pack("{s:I, s:f, s:f, s:f, s:f, s:f}", "count", (json_int_t)s.count, "median_abs", s.median,
                          "p95_abs", s.p95, "max_abs", s.max, "mean_abs", s.mean, "within_0.03",
                          fin_stats_fraction_within(error, n, select, WITHIN));
    if (!e || json_object_set_new(parent, "error", e) != 0)
        return fin_error(FIN_ERR_MEMORY, "out of memory building the summary");
    return FIN_OK;
}

static int cell_stats(json_t *parent, const fin_mesh *mesh, const unsigned char *cells)
{
    static const char *names[] = {"E1", "E2", "area_ratio"};
    for (int k = 0; k < 3; k++)
        FIN_CALL(fin_metrics_add_stats(parent, names[k], fin_mesh_cell_array(mesh, names[k])->reals, mesh->n_cells,
                                       cells));
    return FIN_OK;
}

static int build_summary(const strain_ctrl *ctrl, const fin_mesh *out, const truth_values *truth,
                         const double *node_error, const json_t *upstream, json_t **summary)
{
    int status = FIN_OK;
    fin_metrics_region *regions = NULL;
    size_t n_regions = 0;
    unsigned char *mask = NULL;
    json_t *s = json_object(), *regs = json_object(), *nodes = json_object();
    if (!s || !regs || !nodes) {
        status = fin_error(FIN_ERR_MEMORY, "out of memory building the summary");
        goto cleanup;
    }
    FIN_TRY(cell_stats(s, out, NULL));
    FIN_TRY(fin_metrics_add_stats(nodes, "E1", fin_mesh_point_array(out, "E1")->reals, out->n_points, NULL));
    FIN_TRY(fin_metrics_add_stats(nodes, "E2", fin_mesh_point_array(out, "E2")->reals, out->n_points, NULL));
    json_object_set_new(s, "nodes", nodes);
    nodes = NULL;
    if (truth) {
        FIN_TRY(error_json(s, node_error, out->n_points, NULL));
        json_t *e = json_object_get(s, "error");
        json_object_set_new(e, "truth", json_string(ctrl->truth.path));
        json_object_set_new(e, "mapping", json_string(truth->same_mesh ? "same mesh" : "closest point"));
        json_object_set_new(e, "map_distance_max", json_real(truth->map_max));
        json_object_set_new(e, "map_distance_mean", json_real(truth->map_mean));
    }
    FIN_TRY(fin_metrics_regions(out, &regions, &n_regions));
    mask = fin_malloc(out->n_points ? out->n_points : 1);
    if (!mask) {
        status = fin_error(FIN_ERR_MEMORY, "out of memory for region masks");
        goto cleanup;
    }
    for (size_t k = 0; k < n_regions; k++) {
        json_t *reg = json_object();
        if (!reg || json_object_set_new(regs, regions[k].name, reg) != 0) {
            status = fin_error(FIN_ERR_MEMORY, "out of memory building the summary");
            goto cleanup;
        }
        FIN_TRY(cell_stats(reg, out, regions[k].cells));
        fin_metrics_region_nodes(out, &regions[k], ctrl->region_rule.rule, mask);
        if (truth)
            FIN_TRY(error_json(reg, node_error, out->n_points, mask));
    }
    json_object_set_new(s, "regions", regs);
    regs = NULL;
    json_object_set_new(s, "region_rule", json_string(fin_metrics_region_rule_name(ctrl->region_rule.rule)));
    json_object_set_new(s, "counts", json_pack("{s:I, s:I}", "nodes", (json_int_t)out->n_points, "cells",
                                               (json_int_t)out->n_cells));
    json_object_set_new(s, "inputs", json_pack("{s:s, s:s, s:s?}", "reference", ctrl->reference, "deformed",
                                               ctrl->deformed, "truth", ctrl->truth.path));
    json_object_set_new(s, "output", json_string(ctrl->output.path));
    json_object_set_new(s, "upstream_run", upstream_run(upstream));
    *summary = s;
    s = NULL;
cleanup:
    json_decref(s);
    json_decref(regs);
    json_decref(nodes);
    fin_free(mask);
    fin_metrics_regions_free(&regions, n_regions);
    return status;
}

static int run(const strain_ctrl *ctrl)
{
    int status = FIN_OK;
    double start = fin_metrics_seconds();
    fin_mesh *deformed = NULL, *reference = NULL, *out = NULL;
    double *current = NULL;
    json_t *summary = NULL, *upstream = NULL;
    truth_values truth;
    memset(&truth, 0, sizeof truth);
    int self = strcmp(ctrl->reference, "-") == 0 || strcmp(ctrl->reference, ctrl->deformed) == 0;

    FIN_TRY(fin_mesh_read(ctrl->deformed, &deformed));
    if (deformed->n_cells == 0 || deformed->n_points == 0) {
        status = fin_error(FIN_ERR_INPUT, "%s: empty surface (%zu points, %zu cells)", ctrl->deformed,
                           deformed->n_points, deformed->n_cells);
        goto cleanup;
    }
    upstream = json_deep_copy(deformed->metadata);
    FIN_TRY(fin_mesh_current_points(deformed, &current));
    for (size_t i = 0; i < 3 * deformed->n_points; i++)
        if (!isfinite(current[i])) {
            status = fin_error(FIN_ERR_INPUT, "%s: point %zu: deformed position is not finite", ctrl->deformed, i / 3);
            goto cleanup;
        }
    FIN_TRY(fin_mesh_copy(deformed, &out));
    if (self) {
        if (!fin_mesh_point_array(deformed, "displacement")) {
            status = fin_error(FIN_ERR_INPUT, "%s: no \"displacement\" point array: give the REFERENCE surface",
                               ctrl->deformed);
            goto cleanup;
        }
    } else {
        FIN_TRY(fin_mesh_read(ctrl->reference, &reference));
        FIN_TRY(check_topology(reference, ctrl->reference, deformed, ctrl->deformed));
        FIN_TRY(fin_mesh_set_points(out, reference->n_points, reference->points));
        for (size_t k = 0; k < reference->cell_data.count; k++) { /* region tags the deformed file lacks */
            const fin_array *a = reference->cell_data.items[k];
            if (a->type != FIN_ARRAY_INT || fin_mesh_cell_array(out, a->name))
                continue;
            fin_array *copy;
            FIN_TRY(fin_mesh_add_cell_array(out, a->name, FIN_ARRAY_INT, a->components, &copy));
            memcpy(copy->ints, a->ints, a->tuples * (size_t)a->components * sizeof(int));
        }
    }
    fin_array *u;
    FIN_TRY(fin_mesh_add_point_array(out, "displacement", FIN_ARRAY_REAL, 3, &u));
    for (size_t i = 0; i < 3 * out->n_points; i++)
        u->reals[i] = current[i] - out->points[i];
    FIN_TRY(strain_named(out, current, ctrl->deformed));
    fin_array *node_error = NULL;
    if (ctrl->truth.path) {
        FIN_TRY(truth_load(ctrl->truth.path, out, &truth));
        const double *E1 = fin_mesh_point_array(out, "E1")->reals, *E2 = fin_mesh_point_array(out, "E2")->reals;
        FIN_TRY(add_difference(out, 0, "E1_truth", truth.node_E1, NULL, out->n_points, NULL));
        FIN_TRY(add_difference(out, 0, "E2_truth", truth.node_E2, NULL, out->n_points, NULL));
        FIN_TRY(add_difference(out, 0, "E2_error", E2, truth.node_E2, out->n_points, NULL));
        FIN_TRY(add_difference(out, 0, "E1_error", E1, truth.node_E1, out->n_points, &node_error));
        if (truth.cell_E1) {
            const double *c1 = fin_mesh_cell_array(out, "E1")->reals, *c2 = fin_mesh_cell_array(out, "E2")->reals;
            FIN_TRY(add_difference(out, 1, "E1_truth", truth.cell_E1, NULL, out->n_cells, NULL));
            FIN_TRY(add_difference(out, 1, "E2_truth", truth.cell_E2, NULL, out->n_cells, NULL));
            FIN_TRY(add_difference(out, 1, "E1_error", c1, truth.cell_E1, out->n_cells, NULL));
            FIN_TRY(add_difference(out, 1, "E2_error", c2, truth.cell_E2, out->n_cells, NULL));
        }
    }
    FIN_TRY(build_summary(ctrl, out, ctrl->truth.path ? &truth : NULL, node_error ? node_error->reals : NULL,
                          upstream, &summary));
    json_object_set_new(summary, "timings", json_pack("{s:f}", "wall_s", fin_metrics_seconds() - start));
    json_object_set(summary, "upstream", upstream ? upstream : json_null());
    static const char *const omit[] = {"regions", "upstream", NULL}; /* upstream: DEFORMED's own metadata */
    FIN_TRY(fin_metrics_write(out, "strain", summary, omit, ctrl->output.path, ctrl->json.path));
    json_t *e1 = json_object_get(summary, "E1");
    fin_info("E1 median %.4g [%.4g-%.4g] over %zu cells", json_real_value(json_object_get(e1, "median")),
             json_real_value(json_object_get(e1, "q25")), json_real_value(json_object_get(e1, "q75")), out->n_cells);
    if (ctrl->truth.path) {
        json_t *e = json_object_get(summary, "error");
        fin_info("E1 error vs truth: median |e| %.4g, p95 |e| %.4g, within 0.03: %.1f %%",
                 json_real_value(json_object_get(e, "median_abs")), json_real_value(json_object_get(e, "p95_abs")),
                 100 * json_real_value(json_object_get(e, "within_0.03")));
    }
cleanup:
    json_decref(summary);
    json_decref(upstream);
    truth_free(&truth);
    fin_free(current);
    fin_mesh_destroy(&deformed);
    fin_mesh_destroy(&reference);
    fin_mesh_destroy(&out);
    return status;
}

int main(int argc, char **argv)
{
    strain_ctrl ctrl = {0};
    ctrl.verbosity = FIN_NORMAL;
    ctrl.region_rule.rule = FIN_REGION_ANY;
    fin_log_init(PROGRAM);
    int status = parse(argc, argv, &ctrl);
    fin_log_set_verbosity(ctrl.verbosity);
    if (ctrl.help) {
        usage(stdout);
        return 0;
    }
    if (status != FIN_OK)
        return 2;
    return fin_cli_exit_code(run(&ctrl));
}
