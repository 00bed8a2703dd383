/* bldm.c: finesse-bldm, the fit of a surface to a target surface.
 *
 *     finesse-bldm FE TARGET -o OUT.vtkhdf [--json SUMMARY.json]
 *                  [--region-rule any|all] [-v] [-q] [-h]
 *
 * FE and TARGET are any supported surface or mesh files (.vtkhdf/.hdf, .vtk,
 * .vtp, .stl, .ply).  Both are taken in their current configuration: a file
 * with a "displacement" point array stands for X + u (a stage result).  For
 * every FE node the BLDM of the paper's Appendix A (as its text defines it;
 * the listing's argmax/argmin lines are typos, see bldm_core.h), its forward
 * and backward parts and the point-to-surface distance to the target are
 * computed; the target nodes' distances to the FE surface and the symmetric
 * Hausdorff distance come beside them.
 *
 * OUT: the FE surface at its current positions (points = X + u, the
 * displacement array dropped, X kept as point array reference_position) with
 * point arrays bldm, d_forward, d_backward,
 * distance_to_target (mm), the input's arrays and metadata, and this run's
 * settings, counts and times under metadata "bldm".
 * SUMMARY (JSON): bldm, d_forward, d_backward and distance (FE nodes to the
 * target surface, with target_to_fe inside) statistics, hausdorff, per
 * region statistics under regions.<name>, counts, inputs and times; the
 * keys are listed in docs/readme/metrics.md.
 *
 * Exit status: 0 done, 1 runtime failure, 2 usage.
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#include "bldm_core.h"
#include "cli.h"
#include "fileio.h"
#include "log.h"
#include "mesh.h"
#include "metrics_common.h"
#include "stats.h"
#include "surface_io.h"
#include "units.h"

#include <omp.h>
#include <stdio.h>
#include <string.h>

#define PROGRAM "finesse-bldm"

typedef struct bldm_ctrl {
    const char *fe;     /**< FE surface path */
    const char *target; /**< target surface path */
    struct {
        const char *path;
    } output;           /**< -o OUT.vtkhdf */
    struct {
        const char *path;
    } json;             /**< --json SUMMARY.json */
    struct {
        enum fin_region_rule rule;
    } region_rule;      /**< --region-rule any|all */
    double coverage_distance; /**< --coverage-distance (mm) */
    int verbosity;
    int help;
} bldm_ctrl;

static void usage(FILE *stream)
{
    fprintf(stream,
            "usage: " PROGRAM " FE TARGET -o OUT.vtkhdf [--json SUMMARY.json] [--region-rule any|all]\n"
            "                    [--coverage-distance D] [-v] [-q] [-h]\n"
            "\n"
            "Bidirectional local distance measure (BLDM, FINESSE paper Appendix A) of the FE\n"
            "surface to the target surface, and point-to-surface distances both ways.\n"
            "  FE, TARGET       .vtkhdf .hdf .vtk .vtp .stl .ply; a \"displacement\" point\n"
            "                   array means the current configuration X + u is used\n"
            "  -o OUT           FE surface (current positions) with point arrays bldm,\n"
            "                   d_forward, d_backward, distance_to_target (mm)\n"
            "  --json SUMMARY   statistics (median, q25, q75, p95, max, mean) overall and per\n"
            "                   region (cell tags leaflet, belly, commissure, coaptation)\n"
            "  --region-rule R  a node is in a region if any (default) or all of its cells are\n"
            "  --coverage-distance D  a target point within D (a length, e.g. 0.5 mm) of the FE\n"
            "                   surface is covered (summary \"areas\"; default 0.5 mm, about a\n"
            "                   3D echo voxel)\n"
            "  -v, --verbose more detail    -q, --quiet  errors only    -h, --help  this text\n"
            "Exit status: 0 done, 1 failure, 2 usage.\n");
}

static int parse(int argc, char **argv, bldm_ctrl *ctrl)
{
    fin_cli cli;
    fin_cli_init(&cli, PROGRAM, argc, argv);
    for (const char *arg; (arg = fin_cli_next(&cli));) {
        if (fin_cli_standard(&cli, arg) ||
            fin_metrics_option(&cli, arg, &ctrl->output.path, &ctrl->json.path, &ctrl->region_rule.rule))
            continue;
        else if (!strcmp(arg, "--coverage-distance")) {
            const char *v = NULL;
            char why[160];
            if (!fin_cli_value(&cli, &v, " needs a length (e.g. 0.5 mm)"))
                continue;
            /* the settings' own unit parser ("0.5 mm"; a bare number is refused) */
            if (fin_units_parse(v, FIN_DIM_LENGTH, &ctrl->coverage_distance, why, sizeof why) != FIN_OK)
                fin_cli_error(&cli, "--coverage-distance: %s", why);
            else if (!(ctrl->coverage_distance > 0.0))
                fin_cli_error(&cli, "--coverage-distance: '%s' is not a length > 0", v);
        } else if (fin_cli_is_option(arg))
            fin_cli_unknown(&cli, arg);
        else
            fin_cli_positional(&cli, arg, 2, "FE and TARGET");
    }
    ctrl->help = cli.help;
    ctrl->verbosity = cli.verbosity;
    if (ctrl->help)
        return FIN_OK;
    fin_cli_require_positional(&cli, 2, "FE and TARGET file names");
    ctrl->fe = cli.positional[0];
    ctrl->target = cli.positional[1];
    fin_metrics_check_output(&cli, ctrl->output.path, "point arrays are needed");
    return fin_cli_status(&cli);
}

/* Statistics of the FE node quantities over @p select into @p parent. */
static int add_node_stats(json_t *parent, const fin_bldm_result *r, const unsigned char *select)
{
    FIN_CALL(fin_metrics_add_stats(parent, "bldm", r->bldm, r->n_fe, select));
    FIN_CALL(fin_metrics_add_stats(parent, "d_forward", r->d_forward, r->n_fe, select));
    FIN_CALL(fin_metrics_add_stats(parent, "d_backward", r->d_backward, r->n_fe, select));
    FIN_CALL(fin_metrics_add_stats(parent, "distance", r->distance_to_target, r->n_fe, select));
    return FIN_OK;
}

/* Summary "areas": what BLDM (FE nodes to the target) cannot see.  A target
 * larger than the FE surface, or a part of it no FE point comes near, leaves
 * BLDM small while the leaflets do not fill the image's shape: the share of the
 * target's area whose vertices lie within the coverage distance of the FE
 * surface (each vertex weighted by its share of its cells' area,
 * fin_mesh_node_areas), and the areas themselves.  With a displaced FE surface
 * (X + u) the target's area over the FE's reference area is the mean area
 * stretch the image implies, to compare with the FE's own. */
static int add_areas(json_t *s, const bldm_ctrl *ctrl, const fin_mesh *fe, const double *fe_x,
                     const fin_mesh *target, const double *target_x, const fin_bldm_result *r, int fe_moved)
{
    double *w = fin_malloc((target->n_points > fe->n_points ? target->n_points : fe->n_points) * sizeof *w + 1);
    if (!w)
        return fin_error(FIN_ERR_MEMORY, "out of memory (areas)");
    double fe_area = fin_mesh_node_areas(fe, fe_x, w);
    double fe_reference = fe_moved ? fin_mesh_node_areas(fe, NULL, w) : fe_area;
    double target_area = fin_mesh_node_areas(target, target_x, w), covered = 0.0, used = 0.0;
    for (size_t j = 0; j < target->n_points; j++) {
        if (!r->target_used[j])
            continue;
        used += w[j];
        if (r->distance_to_fe[j] <= ctrl->coverage_distance)
            covered += w[j];
    }
    fin_free(w);
    double fraction = used > 0.0 ? covered / used : 0.0;
    json_t *a = json_object();
    json_object_set_new(a, "fe", json_real(fe_area));
    json_object_set_new(a, "target", json_real(target_area));
    json_object_set_new(a, "fe_over_target", json_real(target_area > 0.0 ? fe_area / target_area : 0.0));
    if (fe_moved && fe_reference > 0.0) {
        json_object_set_new(a, "fe_reference", json_real(fe_reference));
        json_object_set_new(a, "fe_stretch", json_real(fe_area / fe_reference));
        json_object_set_new(a, "target_over_fe_reference", json_real(target_area / fe_reference));
    }
    json_object_set_new(a, "coverage_distance", json_real(ctrl->coverage_distance));
    json_object_set_new(a, "target_covered", json_real(fraction));
    json_object_set_new(s, "areas", a);
    if (fraction < 0.9)
        fin_warning("%s: only %.0f %% of the target's area lies within %g mm of the FE surface %s: BLDM (from "
                    "the FE nodes) does not see the rest; the FE surface is %.3g of the target's area",
                    ctrl->target, 100.0 * fraction, ctrl->coverage_distance, ctrl->fe,
                    target_area > 0.0 ? fe_area / target_area : 0.0);
    return FIN_OK;
}

static int build_summary(const bldm_ctrl *ctrl, const fin_mesh *fe, const double *fe_x, const fin_mesh *target,
                         const double *target_x, const fin_bldm_result *r, int fe_moved, int target_moved,
                         json_t **out)
{
    int status = FIN_OK;
    fin_metrics_region *regions = NULL;
    size_t n_regions = 0;
    unsigned char *mask = NULL;
    json_t *s = json_object(), *regs = json_object();
    if (!s || !regs) {
        status = fin_error(FIN_ERR_MEMORY, "out of memory building the summary");
        goto cleanup;
    }
    FIN_TRY(add_node_stats(s, r, r->fe_used));
    json_t *distance = json_object_get(s, "distance");
    FIN_TRY(fin_metrics_add_stats(distance, "target_to_fe", r->distance_to_fe, r->n_target, r->target_used));
    json_object_set_new(s, "hausdorff", json_real(r->hausdorff));
    FIN_TRY(add_areas(s, ctrl, fe, fe_x, target, target_x, r, fe_moved));
    FIN_TRY(fin_metrics_regions(fe, &regions, &n_regions));
    mask = fin_malloc(fe->n_points ? fe->n_points : 1);
    if (!mask) {
        status = fin_error(FIN_ERR_MEMORY, "out of memory for region masks");
        goto cleanup;
    }
    for (size_t k = 0; k < n_regions; k++) {
        fin_metrics_region_nodes(fe, &regions[k], ctrl->region_rule.rule, mask);
        for (size_t i = 0; i < fe->n_points; i++)
            mask[i] = (unsigned char)(mask[i] && r->fe_used[i]);
        json_t *reg = json_object();
        if (!reg || json_object_set_new(regs, regions[k].name, reg) != 0) {
            status = fin_error(FIN_ERR_MEMORY, "out of memory building the summary");
            goto cleanup;
        }
        FIN_TRY(add_node_stats(reg, r, mask));
    }
    json_object_set_new(s, "regions", regs);
    regs = NULL;
    json_object_set_new(s, "region_rule", json_string(fin_metrics_region_rule_name(ctrl->region_rule.rule)));
    json_object_set_new(s, "counts",
                        json_pack("{s:I, s:I, s:I, s:I, s:I, s:I, s:I}", "fe_nodes", (json_int_t)fe->n_points,
                                  "fe_cells", (json_int_t)fe->n_cells, "fe_nodes_used", (json_int_t)r->fe_used_count,
                                  "target_nodes", (json_int_t)target->n_points, "target_cells",
                                  (json_int_t)target->n_cells, "target_nodes_used",
                                  (json_int_t)r->target_used_count, "target_cells_zero_area",
                                  (json_int_t)r->target_cells_skipped));
    json_object_set_new(s, "inputs",
                        json_pack("{s:s, s:s, s:b, s:b}", "fe", ctrl->fe, "target", ctrl->target,
                                  "fe_displaced", fe_moved, "target_displaced", target_moved));
    json_object_set_new(s, "output", json_string(ctrl->output.path));
    *out = s;
    s = NULL;
cleanup:
    json_decref(s);
    json_decref(regs);
    fin_free(mask);
    fin_metrics_regions_free(&regions, n_regions);
    return status;
}

static int add_result_arrays(fin_mesh *out, const fin_bldm_result *r)
{
    static const char *names[] = {"bldm", "d_forward", "d_backward", "distance_to_target"};
    const double *values[] = {r->bldm, r->d_forward, r->d_backward, r->distance_to_target};
    for (int k = 0; k < 4; k++) {
        fin_array *a;
        FIN_CALL(fin_mesh_add_point_array(out, names[k], FIN_ARRAY_REAL, 1, &a));
        memcpy(a->reals, values[k], r->n_fe * sizeof(double));
    }
    return FIN_OK;
}

static int run(const bldm_ctrl *ctrl)
{
    int status = FIN_OK;
    double start = fin_metrics_seconds();
    fin_mesh *fe = NULL, *target = NULL, *out = NULL;
    double *fe_x = NULL, *target_x = NULL;
    fin_bldm_result r;
    memset(&r, 0, sizeof r);
    json_t *summary = NULL;

    FIN_TRY(fin_mesh_read(ctrl->fe, &fe));
    FIN_TRY(fin_mesh_read(ctrl->target, &target));
    double read_s = fin_metrics_seconds() - start;
    int fe_moved = fin_mesh_point_array(fe, "displacement") != NULL;
    int target_moved = fin_mesh_point_array(target, "displacement") != NULL;
    FIN_TRY(fin_mesh_current_points(fe, &fe_x));
    FIN_TRY(fin_mesh_current_points(target, &target_x));
    fin_verbose("%s: %zu nodes, %zu cells%s; %s: %zu nodes, %zu cells%s", ctrl->fe, fe->n_points, fe->n_cells,
                fe_moved ? " (X + displacement)" : "", ctrl->target, target->n_points, target->n_cells,
                target_moved ? " (X + displacement)" : "");
    FIN_TRY(fin_bldm_compute(fe, fe_x, ctrl->fe, target, target_x, ctrl->target, &r));
    if (r.target_cells_skipped)
        fin_warning("%s: %zu cells of zero area left out", ctrl->target, r.target_cells_skipped);
    if (r.fe_used_count < fe->n_points)
        fin_warning("%s: %zu nodes in no cell left out of the statistics", ctrl->fe,
                    fe->n_points - r.fe_used_count);

    FIN_TRY(fin_mesh_copy(fe, &out));
    if (fe_moved) {
        /* the reference positions go along (point array reference_position): they tell
         * finesse-render which side of the annulus is the atrium (the side the open
         * leaflets do not hang to), which a closed, billowing valve no longer shows */
        fin_array *ref = NULL;
        FIN_TRY(fin_mesh_add_point_array(out, "reference_position", FIN_ARRAY_REAL, 3, &ref));
        memcpy(ref->reals, fe->points, 3 * fe->n_points * sizeof *ref->reals);
    }
    FIN_TRY(fin_mesh_set_points(out, fe->n_points, fe_x));
    fin_mesh_remove_point_array(out, "displacement");
    FIN_TRY(add_result_arrays(out, &r));
    FIN_TRY(build_summary(ctrl, fe, fe_x, target, target_x, &r, fe_moved, target_moved, &summary));
    double total_s = fin_metrics_seconds() - start;
    json_t *timing = json_pack("{s:f, s:f, s:f, s:f, s:i}", "read_s", read_s, "compute_s", r.wall_s,
                               "compute_cpu_s", r.cpu_s, "wall_s", total_s, "threads", omp_get_max_threads());
    json_object_set_new(summary, "timings", timing);
    static const char *const omit[] = {"regions", NULL};
    FIN_TRY(fin_metrics_write(out, "bldm", summary, omit, ctrl->output.path, ctrl->json.path));
    json_t *bldm = json_object_get(summary, "bldm"), *dist = json_object_get(summary, "distance");
    fin_info("BLDM median %.4g [%.4g-%.4g] mm, max %.4g mm; distance median %.4g mm; Hausdorff %.4g mm "
             "(%zu x %zu nodes, %.3f s)",
             json_real_value(json_object_get(bldm, "median")), json_real_value(json_object_get(bldm, "q25")),
             json_real_value(json_object_get(bldm, "q75")), json_real_value(json_object_get(bldm, "max")),
             json_real_value(json_object_get(dist, "median")), r.hausdorff, fe->n_points, target->n_points,
             r.wall_s);
cleanup:
    json_decref(summary);
    fin_bldm_result_free(&r);
    fin_free(fe_x);
    fin_free(target_x);
    fin_mesh_destroy(&fe);
    fin_mesh_destroy(&target);
    fin_mesh_destroy(&out);
    return status;
}

int main(int argc, char **argv)
{
    bldm_ctrl ctrl = {0};
    ctrl.verbosity = FIN_NORMAL;
    ctrl.coverage_distance = 0.5;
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
