/* target.c: finesse-target, a triangulated target surface from a forward (truth) run.
 *
 *     finesse-target FORWARD -o TARGET [--remesh] [--noise SIGMA_MM] [--seed N]
 *                    [--remove TAG[,TAG...]] [--free-edge F --free-edge-curve OUT [--dense]
 *                    [--commissures C --systolic-commissures OUT]] [-v] [-q] [-h]
 *
 * FORWARD: a result with points and point array "displacement" (any format
 * fin_mesh_read reads).  TARGET: .vtk, .stl or .vtkhdf (by extension), the
 * deformed mid-surface as triangles; --remesh makes it share no node with the
 * FE mesh (vertices at cell centres and edge midpoints, see
 * meshing/target_surface.h), --noise adds Gaussian noise along the vertex
 * normals (seeded), --remove leaves out the cells of the named 0/1 cell
 * arrays (e.g. commissure, to mimic a segmentation that misses the
 * commissures).  --free-edge-curve writes the systolic free-edge curve as an image
 * would show it: the control points of the diastolic free-edge curve F carried
 * with the forward's motion along the mesh's free edge (target_surface.h), for
 * finesse-annulus --free-edge; with --dense its points are the mesh's free-edge nodes
 * along it instead (an image at the mesh's resolution, which sees the closed edge's
 * folds), and
 * --systolic-commissures carries the commissure points C the same way.  Settings, counts, the smallest distance of a target vertex
 * to an FE node and the wall time go to metadata "target" (kept in .vtkhdf).
 *
 * Exit status: 0 done, 1 failure, 2 usage.
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#include "cli.h"
#include "inputs.h"
#include "log.h"
#include "mesh.h"
#include "surface_io.h"
#include "target_surface.h"

#include <jansson.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define PROGRAM "finesse-target"

typedef struct target_ctrl {
    const char *input, *output, *free_edge, *free_edge_curve, *commissures, *systolic_commissures;
    fin_target_settings settings;
    char remove_text[256];
    int verbosity, help, dense;
} target_ctrl;

static void usage(FILE *stream)
{
    fprintf(stream,
            "usage: " PROGRAM " FORWARD -o TARGET [--remesh] [--noise SIGMA_MM] [--seed N]\n"
            "                      [--remove TAG[,TAG...]] [--free-edge F --free-edge-curve OUT [--dense]\n"
            "                      [--commissures C --systolic-commissures OUT]] [-v] [-q] [-h]\n"
            "\n"
            "Write the deformed mid-surface of a forward result as a triangulated target.\n"
            "  FORWARD           result with point array \"displacement\" (.vtkhdf .vtk .vtp ...)\n"
            "  -o TARGET         .vtk, .stl or .vtkhdf\n"
            "  --remesh          vertices at cell centres and edge midpoints: no FE node shared\n"
            "  --noise SIGMA     Gaussian noise along the normals, standard deviation in mm (default 0)\n"
            "  --seed N          noise seed (default 1)\n"
            "  --remove TAGS     leave out cells tagged in these cell arrays (commissure,coaptation,...)\n"
            "  --free-edge F     the diastolic free-edge curve (Slicer markups) the forward's mesh was lofted from\n"
            "  --free-edge-curve OUT  write its control points carried with the forward's motion (the\n"
            "                    systolic free edge, for finesse-annulus --free-edge)\n"
            "  --dense           ... at the mesh's free-edge nodes along F instead of F's control points\n"
            "  --commissures C   the commissure points (point list) on F; with\n"
            "  --systolic-commissures OUT  write them carried the same way\n"
            "  -v, --verbose     more detail    -q, --quiet  errors only    -h, --help  this text\n"
            "Exit status: 0 done, 1 failure, 2 usage.\n");
}

static int parse(int argc, char **argv, target_ctrl *c)
{
    fin_cli cli;
    fin_cli_init(&cli, PROGRAM, argc, argv);
    c->settings.seed = 1;
    const char *v = NULL;
    for (const char *a; (a = fin_cli_next(&cli));) {
        if (!strcmp(a, "-o"))
            fin_cli_value(&cli, &c->output, " needs a value");
        else if (!strcmp(a, "--free-edge"))
            fin_cli_value(&cli, &c->free_edge, " needs a value");
        else if (!strcmp(a, "--free-edge-curve"))
            fin_cli_value(&cli, &c->free_edge_curve, " needs a value");
        else if (!strcmp(a, "--commissures"))
            fin_cli_value(&cli, &c->commissures, " needs a value");
        else if (!strcmp(a, "--systolic-commissures"))
            fin_cli_value(&cli, &c->systolic_commissures, " needs a value");
        else if (!strcmp(a, "--dense"))
            c->dense = 1;
        else if (!strcmp(a, "--remesh"))
            c->settings.remesh = 1;
        else if (!strcmp(a, "--noise")) {
            if (!fin_cli_value(&cli, &v, " needs a value"))
                continue;
            char *end = NULL;
            c->settings.noise_sigma = strtod(v, &end);
            if (end && (!strcmp(end, "mm") || !strcmp(end, " mm")))
                end += strlen(end);
            if (!end || *end || !(c->settings.noise_sigma >= 0) || !isfinite(c->settings.noise_sigma))
                fin_cli_error(&cli, "--noise: '%s' is not a length >= 0 in mm", v);
        } else if (!strcmp(a, "--seed")) {
            if (!fin_cli_value(&cli, &v, " needs a value"))
                continue;
            char *end = NULL;
            c->settings.seed = strtoul(v, &end, 10);
            if (!end || *end)
                fin_cli_error(&cli, "--seed: '%s' is not a whole number", v);
        } else if (!strcmp(a, "--remove")) {
            if (!fin_cli_value(&cli, &v, " needs a value"))
                continue;
            snprintf(c->remove_text, sizeof c->remove_text, "%s", v);
            char *save = NULL;
            for (char *tok = strtok_r(c->remove_text, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
                while (*tok == ' ')
                    tok++;
                if (!*tok)
                    continue;
                if (c->settings.n_remove >= FIN_TARGET_MAX_REMOVE) {
                    fin_cli_error(&cli, "--remove: at most %d tags", FIN_TARGET_MAX_REMOVE);
                    break;
                }
                c->settings.remove[c->settings.n_remove++] = tok;
            }
        } else if (fin_cli_standard(&cli, a))
            continue;
        else if (a[0] == '-')
            fin_cli_error(&cli, "unknown option '%s' (see --help)", a);
        else if (!c->input)
            c->input = a;
        else
            fin_cli_error(&cli, "more than one input file ('%s')", a);
    }
    c->help = cli.help;
    c->verbosity = cli.verbosity;
    if (!c->help && (!c->input || !c->output))
        fin_cli_error(&cli, "need FORWARD and -o TARGET");
    if (!c->help && !c->free_edge != !c->free_edge_curve)
        fin_cli_error(&cli, "--free-edge and --free-edge-curve go together");
    if (!c->help && !c->commissures != !c->systolic_commissures)
        fin_cli_error(&cli, "--commissures and --systolic-commissures go together");
    if (!c->help && (c->commissures || c->dense) && !c->free_edge)
        fin_cli_error(&cli, "--dense and --commissures need --free-edge and --free-edge-curve");
    return fin_cli_status(&cli);
}

static int run(const target_ctrl *ctrl)
{
    int status = FIN_OK;
    double start = fin_wall_seconds();
    fin_mesh *forward = NULL, *target = NULL;
    fin_markup *dia = NULL, *dense = NULL, *sys = NULL, *comm = NULL, *comm_sys = NULL;
    FIN_TRY(fin_mesh_read(ctrl->input, &forward));
    double min_distance = 0, curve_off = 0, comm_off = 0;
    FIN_TRY(fin_target_build(forward, &ctrl->settings, &target, &min_distance));
    if (ctrl->free_edge) { /* computed before anything is written */
        FIN_TRY(fin_markup_read(ctrl->free_edge, 0, &dia));
        if (ctrl->dense)
            FIN_TRY(fin_target_densify_curve(forward, dia, ctrl->free_edge, &dense));
        FIN_TRY(fin_target_carry_curve(forward, dense ? dense : dia, ctrl->input, &sys, &curve_off));
        if (curve_off > FIN_TARGET_CURVE_TOLERANCE)
            fin_warning("%s: control points up to %.3f mm from the mesh's free edge (was the mesh lofted from it?)",
                        ctrl->free_edge, curve_off);
        if (ctrl->commissures) {
            FIN_TRY(fin_markup_read(ctrl->commissures, 0, &comm));
            FIN_TRY(fin_target_carry_curve(forward, comm, ctrl->input, &comm_sys, &comm_off));
            if (comm_off > FIN_TARGET_CURVE_TOLERANCE)
                fin_warning("%s: points up to %.3f mm from the mesh's free edge", ctrl->commissures, comm_off);
        }
    }
    json_t *removed = json_array();
    for (size_t r = 0; r < ctrl->settings.n_remove; r++)
        json_array_append_new(removed, json_string(ctrl->settings.remove[r]));
    json_t *info = json_pack("{s:s, s:s, s:b, s:f, s:I, s:o, s:I, s:I, s:f, s:f}", "program", PROGRAM,
                             "forward", ctrl->input, "remesh", ctrl->settings.remesh, "noise_sigma_mm",
                             ctrl->settings.noise_sigma, "seed", (json_int_t)ctrl->settings.seed, "removed",
                             removed, "points", (json_int_t)target->n_points, "triangles",
                             (json_int_t)target->n_cells, "min_distance_to_fe_node_mm", min_distance,
                             "wall_time_s", fin_wall_seconds() - start);
    if (!info)
        FIN_TRY(fin_error(FIN_ERR_MEMORY, "out of memory for metadata"));
    FIN_TRY(fin_mesh_set_metadata(target, "target", info));
    FIN_TRY(fin_mesh_write(target, ctrl->output, FIN_SPACE_LPS));
    fin_info("wrote %s: %zu points, %zu triangles%s; nearest FE node %.4f mm away", ctrl->output,
             target->n_points, target->n_cells, ctrl->settings.remesh ? " (re-meshed)" : "", min_distance);
    if (sys) {
        FIN_TRY(fin_markup_write(sys, ctrl->free_edge_curve));
        fin_info("wrote %s: %zu %s carried (up to %.4f mm off the free edge)", ctrl->free_edge_curve, sys->n_points,
                 dense ? "free-edge nodes" : "control points", curve_off);
    }
    if (comm_sys) {
        FIN_TRY(fin_markup_write(comm_sys, ctrl->systolic_commissures));
        fin_info("wrote %s: %zu points carried", ctrl->systolic_commissures, comm_sys->n_points);
    }
cleanup:
    fin_mesh_destroy(&forward);
    fin_mesh_destroy(&target);
    fin_markup_destroy(&dia);
    fin_markup_destroy(&dense);
    fin_markup_destroy(&sys);
    fin_markup_destroy(&comm);
    fin_markup_destroy(&comm_sys);
    return status;
}

int main(int argc, char **argv)
{
    target_ctrl ctrl;
    memset(&ctrl, 0, sizeof ctrl);
    fin_log_init(PROGRAM);
    if (parse(argc, argv, &ctrl) != FIN_OK) {
        usage(stderr);
        return 2;
    }
    if (ctrl.help) {
        usage(stdout);
        return 0;
    }
    fin_log_set_verbosity(ctrl.verbosity);
    return fin_cli_exit_code(run(&ctrl));
}
