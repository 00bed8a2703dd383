/* convert.c: finesse-convert, any supported mesh or surface file to VTKHDF,
 * legacy .vtk or .stl.
 *
 *     finesse-convert IN OUT [--space LPS|RAS] [--binary] [--ascii] [-v] [-q] [-h]
 *
 * IN is read by fin_mesh_read (.vtkhdf/.hdf, .vtk, .vtp, .stl, .ply; RAS
 * input is converted to the internal LPS frame), validated, and written by
 * fin_mesh_write's format for OUT's extension (.vtkhdf/.hdf, .vtk, .stl) in
 * the frame --space asks for (default LPS, what Slicer reads by default).
 * Point and cell arrays are kept where the format holds them (VTKHDF and
 * .vtk: all of them; .stl: none, the geometry only); the input's metadata is
 * carried forward and this run's settings, counts and wall time are added
 * under metadata "convert" (read_wall_time_s: the time to read and check IN).
 *
 * Exit status: 0 done, 1 runtime failure (unreadable or malformed input,
 * write failure), 2 usage (bad option, wrong arguments, unsupported extension).
 * Structure after GMT modules: a control struct, usage(), parse() that reports
 * every bad option before giving up, run(), and main() that owns lifetime.
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#include "cli.h"
#include "fileio.h"
#include "log.h"
#include "mesh.h"
#include "surface_io.h"
#include "vtkhdf.h"

#include <stdio.h>
#include <string.h>
#include <time.h>

#define PROGRAM "finesse-convert"

/** The command line, one sub-struct per option. */
typedef struct convert_ctrl {
    const char *input;  /**< IN path */
    const char *output; /**< OUT path */
    struct {
        enum fin_space space;
    } space;            /**< --space LPS|RAS: frame of OUT */
    struct {
        int active;
    } binary;           /**< --binary: binary legacy .vtk */
    struct {
        int active;
    } ascii;            /**< --ascii: ASCII .stl */
    int verbosity;      /**< FIN_QUIET .. FIN_VERBOSE */
    int help;           /**< -h given */
} convert_ctrl;

static void usage(FILE *stream)
{
    fprintf(stream,
            "usage: " PROGRAM " IN OUT [--space LPS|RAS] [--binary] [--ascii] [-v] [-q] [-h]\n"
            "\n"
            "Convert a mesh or surface file; the formats are chosen by the extensions.\n"
            "  IN            .vtkhdf .hdf .vtk .vtp .stl .ply\n"
            "  OUT           .vtkhdf .hdf (VTKHDF 1.0 UnstructuredGrid), .vtk (legacy VTK),\n"
            "                .stl (geometry only: arrays are dropped)\n"
            "  --space S     frame of OUT: LPS (default) or RAS; RAS input is read as LPS\n"
            "  --binary      write legacy .vtk as binary (default ASCII)\n"
            "  --ascii       write .stl as ASCII (default binary)\n"
            "  -v, --verbose more detail    -q, --quiet  errors only    -h, --help  this text\n"
            "Exit status: 0 done, 1 failure, 2 usage.\n");
}

static int is_readable_extension(const char *extension)
{
    static const char *known[] = {".vtkhdf", ".hdf", ".vtk", ".vtp", ".stl", ".ply"};
    for (size_t i = 0; i < sizeof known / sizeof known[0]; i++)
        if (strcmp(extension, known[i]) == 0)
            return 1;
    return 0;
}

static int is_writable_extension(const char *extension)
{
    return strcmp(extension, ".vtkhdf") == 0 || strcmp(extension, ".hdf") == 0 ||
           strcmp(extension, ".vtk") == 0 || strcmp(extension, ".stl") == 0;
}

/** Parse the command line into @p ctrl; reports every problem, then returns FIN_ERR_USAGE. */
static int parse(int argc, char **argv, convert_ctrl *ctrl)
{
    fin_cli cli;
    fin_cli_init(&cli, PROGRAM, argc, argv);
    for (const char *arg; (arg = fin_cli_next(&cli));) {
        if (fin_cli_standard(&cli, arg)) {
            continue;
        } else if (strcmp(arg, "--binary") == 0) {
            ctrl->binary.active = 1;
        } else if (strcmp(arg, "--ascii") == 0) {
            ctrl->ascii.active = 1;
        } else if (strcmp(arg, "--space") == 0 || strncmp(arg, "--space=", 8) == 0) {
            const char *value = arg[7] == '=' ? arg + 8 : fin_cli_next(&cli);
            if (value && strcmp(value, "LPS") == 0)
                ctrl->space.space = FIN_SPACE_LPS;
            else if (value && strcmp(value, "RAS") == 0)
                ctrl->space.space = FIN_SPACE_RAS;
            else
                fin_cli_error(&cli, "--space: expected LPS or RAS, got \"%s\"", value ? value : "");
        } else if (fin_cli_is_option(arg)) {
            fin_cli_unknown(&cli, arg);
        } else {
            fin_cli_positional(&cli, arg, 2, "IN and OUT");
        }
    }
    ctrl->help = cli.help;
    ctrl->verbosity = cli.verbosity;
    if (ctrl->help)
        return FIN_OK;
    if (fin_cli_require_positional(&cli, 2, "IN and OUT file names")) {
        ctrl->input = cli.positional[0];
        ctrl->output = cli.positional[1];
        const char *in = fin_path_extension(ctrl->input);
        if (!is_readable_extension(in))
            fin_cli_error(&cli, "%s: cannot read \"%s\" files (IN: .vtkhdf .hdf .vtk .vtp .stl .ply)",
                          ctrl->input, in);
        const char *out = fin_path_extension(ctrl->output);
        if (!is_writable_extension(out)) {
            fin_cli_error(&cli, "%s: cannot write \"%s\" files (OUT: .vtkhdf .hdf .vtk .stl)",
                          ctrl->output, out);
        } else {
            if (ctrl->binary.active && strcmp(out, ".vtk") != 0)
                fin_cli_error(&cli, "--binary applies to .vtk output only");
            if (ctrl->ascii.active && strcmp(out, ".stl") != 0)
                fin_cli_error(&cli, "--ascii applies to .stl output only");
        }
    }
    return fin_cli_status(&cli);
}

static double seconds_now(void)
{
    struct timespec now;
    clock_gettime(CLOCK_MONOTONIC, &now);
    return (double)now.tv_sec + 1e-9 * (double)now.tv_nsec;
}

/** Record this run's settings, counts and time under metadata "convert". */
static int record_run(fin_mesh *mesh, const convert_ctrl *ctrl, double seconds)
{
    json_t *input_space = json_object_get(mesh->metadata, "input_space");
    json_t *record = json_pack("{s:s, s:s, s:s, s:s?, s:b, s:b, s:I, s:I, s:I, s:I, s:f}",
                               "input", ctrl->input, "output", ctrl->output, "output_space",
                               ctrl->space.space == FIN_SPACE_RAS ? "RAS" : "LPS", "input_space",
                               json_is_string(input_space) ? json_string_value(input_space) : NULL,
                               "binary", ctrl->binary.active, "ascii", ctrl->ascii.active, "points",
                               (json_int_t)mesh->n_points, "cells", (json_int_t)mesh->n_cells,
                               "point_arrays", (json_int_t)mesh->point_data.count, "cell_arrays",
                               (json_int_t)mesh->cell_data.count, "read_wall_time_s", seconds);
    return fin_mesh_set_metadata(mesh, "convert", record);
}

/** Read, record, write. */
static int run(const convert_ctrl *ctrl)
{
    int status = FIN_OK;
    fin_mesh *mesh = NULL;
    double start = seconds_now();
    FIN_TRY(fin_mesh_read(ctrl->input, &mesh));
    fin_verbose("%s: %zu points, %zu cells, %zu point arrays, %zu cell arrays", ctrl->input,
                mesh->n_points, mesh->n_cells, mesh->point_data.count, mesh->cell_data.count);
    const char *out = fin_path_extension(ctrl->output);
    if (strcmp(out, ".stl") == 0 && (mesh->point_data.count || mesh->cell_data.count))
        fin_verbose("%s: STL holds no arrays: %zu point and %zu cell arrays dropped", ctrl->output,
                    mesh->point_data.count, mesh->cell_data.count);
    FIN_TRY(record_run(mesh, ctrl, seconds_now() - start));
    if (strcmp(out, ".vtk") == 0)
        FIN_TRY(fin_vtk_legacy_write(mesh, ctrl->output, ctrl->space.space, ctrl->binary.active));
    else if (strcmp(out, ".stl") == 0)
        FIN_TRY(fin_stl_write(mesh, ctrl->output, ctrl->space.space, !ctrl->ascii.active));
    else
        FIN_TRY(fin_vtkhdf_write(mesh, ctrl->output, ctrl->space.space));
    fin_info("%s -> %s: %zu points, %zu cells (%s), %.3f s", ctrl->input, ctrl->output, mesh->n_points,
             mesh->n_cells, ctrl->space.space == FIN_SPACE_RAS ? "RAS" : "LPS", seconds_now() - start);
cleanup:
    fin_mesh_destroy(&mesh);
    return status;
}

int main(int argc, char **argv)
{
    convert_ctrl ctrl = {0};
    ctrl.space.space = FIN_SPACE_LPS;
    ctrl.verbosity = FIN_NORMAL;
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
