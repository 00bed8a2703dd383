/* loft.c: finesse-loft, curves to a tagged quad shell mesh (or tags for an imported mesh).
 *
 *     finesse-loft -o MESH.vtkhdf [-c CASE.ini] [--set S.K=V]... [--annulus F]...
 *                  [--free-edge F]... [--commissures F]... [--import MESH] [--medial SURFACE]
 *                  [--element-size LENGTH] [-v] [-q] [-h]
 *
 * Inputs come from the command line or else, when a case config is given
 * (-c), from its [case] keys (annulus, free_edge, commissures,
 * free_edge_commissures, mesh, medial_surface; comma-separated lists allowed,
 * names relative to the case folder).  What is done depends on them (meshing/lofting.h has the methods):
 *   --import / [case] mesh given  tag that mesh (boundary nodes near the annulus
 *                                 curve are annulus, the rest free edge; leaflets and
 *                                 regions from the commissures);
 *   no free edge                  O-grid disc inside the closed annulus curve (TC1);
 *   one closed annulus + free edge  whole valve split at the commissures;
 *   n open annulus/free-edge pairs  one leaflet per pair (TC2).
 * Commissure points from all the given point lists go to the nearer curve and
 * must lie within [mesh] curve_tolerance of it; they are matched by label or
 * by order, and must come in the same order along both curves.  Curves must
 * run the same way (else an error; reverse one in Slicer).  With a medial
 * surface, nodes off the annulus and free edge are moved to their closest
 * point on it.  Normals point to the atrium; the quality report goes to stdout
 * and metadata "loft"; inverted/degenerate cells, or a scaled Jacobian below
 * [mesh] min_scaled_jacobian, are refused and nothing is written.
 *
 * Exit status: 0 done, 1 failure, 2 usage.
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#include "bvh.h"
#include "cli.h"
#include "config.h"
#include "inputs.h"
#include "lofting.h"
#include "log.h"
#include "mesh.h"
#include "quality.h"
#include "surface_io.h"

#include <jansson.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define PROGRAM "finesse-loft"
enum { MAX_SETS = 64 };

typedef struct loft_ctrl {
    const char *output;                /**< -o */
    const char *config;                /**< -c */
    int n_sets;
    const char *sets[MAX_SETS + 1];    /**< --set and --element-size */
    char size_set[96];                 /**< storage for --element-size */
    fin_file_list annulus, free_edge, commissures;
    const char *import;                /**< --import */
    const char *medial;                /**< --medial */
    int verbosity;
    int help;
} loft_ctrl;

static void usage(FILE *stream)
{
    fprintf(stream,
            "usage: " PROGRAM " -o MESH.vtkhdf [-c CASE.ini] [--set S.K=V]... [--annulus F]...\n"
            "                    [--free-edge F]... [--commissures F]... [--import MESH] [--medial SURFACE]\n"
            "                    [--element-size LENGTH] [-v] [-q] [-h]\n"
            "\n"
            "Loft a quad shell mesh between the annulus and free-edge curves (Slicer markups),\n"
            "or fill a closed boundary (no free edge), or tag an imported leaflet mesh.\n"
            "  -o MESH.vtkhdf     output mesh (.vtkhdf, or .vtk)\n"
            "  -c CASE.ini        case settings: [case] file names, [mesh] sizes and bands\n"
            "  --set S.K=V        override a setting (repeatable), e.g. --set mesh.element_size=0.5mm\n"
            "  --annulus F        annulus curve (repeat for one open curve per leaflet)\n"
            "  --free-edge F      free-edge curve (same count and order as --annulus)\n"
            "  --commissures F    commissure point list(s), on the annulus and/or free edge\n"
            "  --import MESH      tag this mesh (.vtk .vtp .stl .ply .vtkhdf) instead of lofting\n"
            "  --medial SURFACE   pull interior nodes onto this medial surface\n"
            "  --element-size L   same as --set mesh.element_size=L (e.g. 0.5mm)\n"
            "  -v, --verbose      more detail    -q, --quiet  errors only    -h, --help  this text\n"
            "Exit status: 0 done, 1 failure, 2 usage.\n");
}

static int parse(int argc, char **argv, loft_ctrl *ctrl)
{
    fin_cli cli;
    fin_cli_init(&cli, PROGRAM, argc, argv);
    const char *value = NULL;
    for (const char *a; (a = fin_cli_next(&cli));) {
        if (fin_cli_standard(&cli, a))
            continue;
        else if (!strcmp(a, "-o"))
            fin_cli_value(&cli, &ctrl->output, " needs a value");
        else if (!strcmp(a, "-c"))
            fin_cli_value(&cli, &ctrl->config, " needs a value");
        else if (!strcmp(a, "--set") || !strcmp(a, "--element-size")) {
            if (!fin_cli_value(&cli, &value, " needs a value"))
                continue;
            if (!strcmp(a, "--element-size")) {
                snprintf(ctrl->size_set, sizeof ctrl->size_set, "mesh.element_size=%s", value);
                value = ctrl->size_set;
            }
            if (!fin_cli_add_set(ctrl->sets, &ctrl->n_sets, MAX_SETS, value))
                fin_cli_error(&cli, "too many --set options");
        } else if (!strcmp(a, "--annulus") || !strcmp(a, "--free-edge") || !strcmp(a, "--commissures")) {
            fin_file_list *list = !strcmp(a, "--annulus")     ? &ctrl->annulus
                                  : !strcmp(a, "--free-edge") ? &ctrl->free_edge
                                                              : &ctrl->commissures;
            if (fin_cli_value(&cli, &value, " needs a value") && fin_file_list_add(list, value) != FIN_OK)
                cli.errors++; /* reported by fin_file_list_add */
        } else if (!strcmp(a, "--import"))
            fin_cli_value(&cli, &ctrl->import, " needs a value");
        else if (!strcmp(a, "--medial"))
            fin_cli_value(&cli, &ctrl->medial, " needs a value");
        else
            fin_cli_error(&cli, "unknown argument '%s' (see --help)", a);
    }
    ctrl->help = cli.help;
    ctrl->verbosity = cli.verbosity;
    if (!ctrl->help && !ctrl->output)
        fin_cli_error(&cli, "no output file (-o MESH.vtkhdf)");
    return fin_cli_status(&cli);
}

static int settings_from_config(const fin_config *cfg, fin_loft_settings *s)
{
    fin_loft_settings_default(s);
    s->element_size = fin_config_real(cfg, "mesh", "element_size");
    s->radial = (int)fin_config_int(cfg, "mesh", "radial_elements");
    s->circumferential = (int)fin_config_int(cfg, "mesh", "circumferential_elements");
    s->commissure_band = fin_config_real(cfg, "mesh", "commissure_band");
    s->coaptation_band = fin_config_real(cfg, "mesh", "coaptation_band");
    s->belly_fraction = fin_config_real(cfg, "mesh", "belly_fraction");
    s->smoothing_iterations = (int)fin_config_int(cfg, "mesh", "smoothing_iterations");
    size_t n = 0;
    const double *dir = fin_config_real_list(cfg, "mesh", "atrium_direction", &n);
    if (n != 0 && n != 3)
        return fin_error(FIN_ERR_USAGE, "[mesh] atrium_direction needs 3 numbers (x, y, z), got %zu", n);
    if (n == 3) {
        for (int k = 0; k < 3; k++)
            s->atrium[k] = dir[k];
        if (!(dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2] > 0))
            return fin_error(FIN_ERR_USAGE, "[mesh] atrium_direction is the zero vector");
    }
    return FIN_OK;
}

/* Move nodes that are neither annulus nor free edge to the closest point of the surface. */
static int pull_to_medial(fin_mesh *mesh, const char *path, double *max_move)
{
    int status = FIN_OK;
    fin_mesh *surface = NULL;
    fin_bvh *bvh = NULL;
    int64_t *tri = NULL;
    size_t n_tri = 0;
    *max_move = 0;
    FIN_TRY(fin_mesh_read(path, &surface));
    FIN_TRY(fin_mesh_triangulate(surface, &tri, &n_tri, NULL));
    FIN_TRY(fin_bvh_create(surface->n_points, surface->points, n_tri, tri, &bvh));
    const fin_array *ann = fin_mesh_point_array(mesh, "annulus"), *fe = fin_mesh_point_array(mesh, "free_edge");
    for (size_t i = 0; i < mesh->n_points; i++) {
        if ((ann && ann->ints[i]) || (fe && fe->ints[i]))
            continue;
        fin_bvh_nearest hit;
        if (fin_bvh_nearest_point(bvh, mesh->points + 3 * i, HUGE_VAL, &hit)) {
            double d = sqrt(hit.distance2);
            if (d > *max_move)
                *max_move = d;
            memcpy(mesh->points + 3 * i, hit.point, 3 * sizeof(double));
        }
    }
cleanup:
    fin_bvh_destroy(&bvh);
    fin_free(tri);
    fin_mesh_destroy(&surface);
    return status;
}

/* Agreement of our tags with tags the imported file already had (reported, not used). */
static json_t *compare_tags(const fin_mesh *mesh, fin_array *const old[3])
{
    const char *names[3] = {"annulus", "free_edge", "leaflet"};
    json_t *out = json_object();
    for (int k = 0; k < 3; k++) {
        if (!old[k])
            continue;
        const fin_array *now = k < 2 ? fin_mesh_point_array(mesh, names[k]) : fin_mesh_cell_array(mesh, names[k]);
        size_t same = 0;
        for (size_t i = 0; i < now->tuples && i < old[k]->tuples; i++)
            same += now->ints[i] == old[k]->ints[i];
        fin_info("import: %s agrees with the input file's own tags at %zu of %zu %s", names[k], same,
                 now->tuples, k < 2 ? "nodes" : "cells");
        json_object_set_new(out, names[k], json_pack("{s:I, s:I}", "same", (json_int_t)same, "of",
                                                     (json_int_t)now->tuples));
    }
    return out;
}

static int run(loft_ctrl *ctrl)
{
    int status = FIN_OK;
    double start = fin_wall_seconds();
    fin_config *cfg = NULL;
    fin_curve *annulus[FIN_MAX_FILES] = {0}, *free_edge[FIN_MAX_FILES] = {0};
    fin_point_pool pool = {0};
    double *sA = NULL, *sF = NULL;
    const char **labA = NULL, **labF = NULL;
    size_t nA = 0, nF = 0;
    fin_mesh *mesh = NULL;
    fin_array *old[3] = {NULL, NULL, NULL};
    char *import_path = NULL, *medial_path = NULL;
    const char *mode = "";
    FIN_TRY(fin_config_load(ctrl->config, ctrl->n_sets, ctrl->sets, &cfg));
    /* File names come from the case config only when one is given (-c): the
     * schema's defaults are the names of a SlicerHeart export, not files here. */
    int from_case = ctrl->config != NULL;
    if (ctrl->annulus.count == 0 && from_case)
        FIN_TRY(fin_config_file_list(cfg, "case", "annulus", &ctrl->annulus));
    if (ctrl->free_edge.count == 0 && from_case)
        FIN_TRY(fin_config_file_list(cfg, "case", "free_edge", &ctrl->free_edge));
    if (ctrl->commissures.count == 0 && from_case) {
        FIN_TRY(fin_config_file_list(cfg, "case", "commissures", &ctrl->commissures));
        FIN_TRY(fin_config_file_list(cfg, "case", "free_edge_commissures", &ctrl->commissures));
    }
    if (ctrl->import)
        import_path = fin_strdup(ctrl->import);
    else if (from_case)
        FIN_TRY(fin_config_file(cfg, "case", "mesh", &import_path));
    if (ctrl->medial)
        medial_path = fin_strdup(ctrl->medial);
    else if (from_case)
        FIN_TRY(fin_config_file(cfg, "case", "medial_surface", &medial_path));
    if ((ctrl->import && !import_path) || (ctrl->medial && !medial_path))
        FIN_TRY(fin_error(FIN_ERR_MEMORY, "out of memory for a file name"));
    fin_loft_settings s;
    FIN_TRY(settings_from_config(cfg, &s));
    double tolerance = fin_config_real(cfg, "mesh", "curve_tolerance");
    if (!(s.element_size > 0) && s.radial <= 0)
        FIN_TRY(fin_error(FIN_ERR_USAGE, "[mesh] element_size is 0 and no element counts are given"));
    if (!(s.element_size > 0))
        s.element_size = 1; /* counts given; the size only scales clamps */
    if (ctrl->annulus.count == 0)
        FIN_TRY(fin_error(FIN_ERR_USAGE, "no annulus curve (--annulus or [case] annulus)"));
    size_t n_pairs = ctrl->annulus.count;
    if (ctrl->free_edge.count && ctrl->free_edge.count != n_pairs)
        FIN_TRY(fin_error(FIN_ERR_USAGE, "%zu annulus curves but %zu free-edge curves", n_pairs,
                          ctrl->free_edge.count));
    int closed = 1;
    for (size_t l = 0; l < n_pairs; l++) {
        int need = (n_pairs > 1 || import_path || !ctrl->free_edge.count) ? (n_pairs > 1 ? 0 : 1) : -1;
        FIN_TRY(fin_curve_read(ctrl->annulus.names[l], need, "annulus", &annulus[l], &closed));
        if (ctrl->free_edge.count) {
            FIN_TRY(fin_curve_read(ctrl->free_edge.names[l], closed, "free edge", &free_edge[l], NULL));
            FIN_TRY(fin_curves_check_direction(annulus[l], free_edge[l], ctrl->free_edge.names[l]));
        }
    }
    if (ctrl->commissures.count)
        FIN_TRY(fin_point_pool_read(&ctrl->commissures, &pool));
    if (closed && pool.count) {
        FIN_TRY(fin_point_pool_assign(&pool, annulus[0], free_edge[0], tolerance, &sA, &labA, &nA,
                                      &sF, &labF, &nF));
        if (free_edge[0])
            FIN_TRY(fin_commissures_order(annulus[0], sA, labA, free_edge[0], sF, labF, nA, NULL));
        else {
            /* annulus only: sort along it */
            for (size_t i = 1; i < nA; i++)
                for (size_t j = i; j > 0 && fin_curve_forward_distance(annulus[0], sA[0], sA[j]) <
                                                fin_curve_forward_distance(annulus[0], sA[0], sA[j - 1]); j--) {
                    double t = sA[j];
                    sA[j] = sA[j - 1];
                    sA[j - 1] = t;
                }
        }
    } else if (!closed && pool.count)
        FIN_TRY(fin_error(FIN_ERR_INPUT, "commissure points given for open leaflet curves (one leaflet per "
                                         "curve pair has no commissures)"));

    if (import_path) {
        mode = "import";
        FIN_TRY(fin_mesh_read(import_path, &mesh));
        const char *names[3] = {"annulus", "free_edge", "leaflet"};
        for (int k = 0; k < 3; k++) {
            const fin_array *a = k < 2 ? fin_mesh_point_array(mesh, names[k]) : fin_mesh_cell_array(mesh, names[k]);
            if (a && a->type == FIN_ARRAY_INT && a->components == 1) {
                old[k] = fin_calloc(1, sizeof *old[k]);
                if (!old[k])
                    FIN_TRY(fin_error(FIN_ERR_MEMORY, "out of memory"));
                old[k]->tuples = a->tuples;
                old[k]->ints = fin_malloc((a->tuples ? a->tuples : 1) * sizeof(int));
                if (!old[k]->ints)
                    FIN_TRY(fin_error(FIN_ERR_MEMORY, "out of memory"));
                memcpy(old[k]->ints, a->ints, a->tuples * sizeof(int));
            }
        }
        if (!closed)
            FIN_TRY(fin_error(FIN_ERR_INPUT, "%s: import needs a closed annulus curve", ctrl->annulus.names[0]));
        FIN_TRY(fin_tags_import(mesh, annulus[0], free_edge[0], sA, free_edge[0] ? sF : NULL, nA,
                                tolerance, &s));
    } else if (!free_edge[0]) {
        mode = "disc";
        FIN_TRY(fin_loft_disc(annulus[0], &s, &mesh));
    } else if (closed) {
        mode = "valve";
        if (nA == 0)
            FIN_TRY(fin_error(FIN_ERR_INPUT, "a closed annulus and free edge need at least one commissure "
                                             "on each (--commissures or [case] commissures)"));
        FIN_TRY(fin_loft_valve(annulus[0], free_edge[0], sA, sF, nA, &s, &mesh));
    } else {
        mode = "leaflets";
        FIN_TRY(fin_loft_leaflets((const fin_curve *const *)annulus, (const fin_curve *const *)free_edge,
                                  n_pairs, &s, &mesh));
    }
    double medial_move = 0;
    if (medial_path) {
        FIN_TRY(pull_to_medial(mesh, medial_path, &medial_move));
        fin_info("medial surface %s: interior nodes moved by up to %.3f mm", medial_path, medial_move);
    }
    fin_mesh_quality q;
    FIN_TRY(fin_mesh_quality_compute(mesh, &q));
    fin_mesh_quality_print(&q);
    FIN_TRY(fin_mesh_quality_check(&q, fin_config_real(cfg, "mesh", "min_scaled_jacobian"), ctrl->output));
    FIN_TRY(fin_mesh_validate(mesh, ctrl->output));
    /* Metadata: settings, inputs, counts, quality, wall time. */
    {
        json_t *inputs = json_object(), *files = json_array();
        for (size_t l = 0; l < n_pairs; l++) {
            json_array_append_new(files, json_string(ctrl->annulus.names[l]));
            if (ctrl->free_edge.count)
                json_array_append_new(files, json_string(ctrl->free_edge.names[l]));
        }
        for (size_t l = 0; l < ctrl->commissures.count; l++)
            json_array_append_new(files, json_string(ctrl->commissures.names[l]));
        json_object_set_new(inputs, "curves_and_points", files);
        if (import_path)
            json_object_set_new(inputs, "import", json_string(import_path));
        if (medial_path)
            json_object_set_new(inputs, "medial_surface", json_string(medial_path));
        json_t *loft = json_object_get(mesh->metadata, "loft");
        json_t *info = json_pack("{s:s, s:s, s:o, s:I, s:f, s:f, s:o, s:f}", "program", PROGRAM, "mode", mode,
                                 "inputs", inputs, "commissures", (json_int_t)nA, "element_size_mm",
                                 s.element_size, "curve_tolerance_mm", tolerance, "quality",
                                 fin_mesh_quality_to_json(&q), "medial_max_move_mm", medial_move);
        if (!info)
            FIN_TRY(fin_error(FIN_ERR_MEMORY, "out of memory for metadata"));
        if (loft)
            json_object_update(info, loft);
        if (import_path) {
            json_t *cmp = compare_tags(mesh, old);
            json_object_set_new(info, "input_tag_agreement", cmp);
        }
        json_object_set_new(info, "wall_time_s", json_real(fin_wall_seconds() - start));
        FIN_TRY(fin_mesh_set_metadata(mesh, "loft", info));
        FIN_TRY(fin_mesh_set_metadata(mesh, "settings", fin_config_to_json(cfg)));
    }
    FIN_TRY(fin_mesh_write(mesh, ctrl->output, FIN_SPACE_LPS));
    fin_info("wrote %s (%s: %zu points, %zu cells, %zu commissures)", ctrl->output, mode, mesh->n_points,
             mesh->n_cells, nA);
cleanup:
    for (int k = 0; k < 3; k++)
        if (old[k]) {
            fin_free(old[k]->ints);
            fin_free(old[k]);
        }
    for (size_t l = 0; l < FIN_MAX_FILES; l++) {
        fin_curve_destroy(&annulus[l]);
        fin_curve_destroy(&free_edge[l]);
    }
    fin_point_pool_clear(&pool);
    fin_free(sA);
    fin_free(sF);
    fin_free(labA);
    fin_free(labF);
    fin_free(import_path);
    fin_free(medial_path);
    fin_mesh_destroy(&mesh);
    fin_config_destroy(&cfg);
    return status;
}

int main(int argc, char **argv)
{
    loft_ctrl ctrl;
    memset(&ctrl, 0, sizeof ctrl);
    fin_log_init(PROGRAM);
    int parsed = parse(argc, argv, &ctrl);
    int code;
    if (parsed != FIN_OK) {
        usage(stderr);
        code = 2;
    } else if (ctrl.help) {
        usage(stdout);
        code = 0;
    } else {
        fin_log_set_verbosity(ctrl.verbosity);
        code = fin_cli_exit_code(run(&ctrl));
    }
    fin_file_list_clear(&ctrl.annulus);
    fin_file_list_clear(&ctrl.free_edge);
    fin_file_list_clear(&ctrl.commissures);
    return code;
}
