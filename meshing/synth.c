/* synth.c: finesse-synth, the inputs of the paper's synthetic test cases.
 *
 *     finesse-synth tc1|tc2|tc3 -o CASE_DIR [-c CONFIG] [--set SECTION.KEY=VALUE]... [-v] [-q] [-h]
 *
 * Writes into CASE_DIR what a 3D Slicer user would have made for the case
 * (meshing/synthetic.h has the geometry), under the file names of the
 * config's [case] keys:
 *   annulus (ClosedCurve; tc2: one open Curve per leaflet, comma-separated names),
 *   free_edge (tc2, tc3), commissures and free_edge_commissures (tc3, point
 *   lists PM, AL), [chordae] papillary_points (tc2, tc3, point list),
 *   chordae (tc2, tc3: JSON, see docs/readme/meshing.md), synth.json (the
 *   parameters in internal units, counts, wall time) and, last, case.ini: a
 *   copy of CONFIG (comments and sources kept) or, when there is no CONFIG or
 *   --set changed something, the settings written out with the dimensions used.
 * Without CONFIG the built-in defaults of the case are used (the values of
 * configs/tcN.ini).  On failure every file this run wrote is removed.
 *
 * Exit status: 0 done, 1 failure, 2 usage.
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#include "cli.h"
#include "config.h"
#include "fileio.h"
#include "inputs.h"
#include "log.h"
#include "markups.h"
#include "synthetic.h"

#include <jansson.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#define PROGRAM "finesse-synth"
enum { MAX_SETS = 64, MAX_WRITTEN = 16 };

typedef struct synth_ctrl {
    int test_case;          /**< 1..3 from the positional argument */
    const char *output;     /**< -o CASE_DIR */
    const char *config;     /**< -c CONFIG (NULL: built-in defaults) */
    int n_sets;
    const char *sets[MAX_SETS]; /**< --set overrides */
    int verbosity;
    int help;
} synth_ctrl;

static void usage(FILE *stream)
{
    fprintf(stream,
            "usage: " PROGRAM " tc1|tc2|tc3 -o CASE_DIR [-c CONFIG] [--set SECTION.KEY=VALUE]... [-v] [-q] [-h]\n"
            "\n"
            "Write the Slicer-style inputs of a synthetic test case (curves, commissures,\n"
            "papillary tips, chordae) and its case.ini into CASE_DIR (created if missing).\n"
            "  tc1|tc2|tc3      membrane | two-leaflet contact | stereotypical mitral valve\n"
            "  -o CASE_DIR      output folder\n"
            "  -c CONFIG        case config with the dimensions (configs/tcN.ini); default:\n"
            "                   the built-in values of the case (the same as configs/tcN.ini)\n"
            "  --set S.K=V      override one setting (repeatable), e.g. --set case.radius=12mm\n"
            "  -v, --verbose    more detail    -q, --quiet  errors only    -h, --help  this text\n"
            "Exit status: 0 done, 1 failure, 2 usage.\n");
}

static int parse(int argc, char **argv, synth_ctrl *ctrl)
{
    fin_cli cli;
    fin_cli_init(&cli, PROGRAM, argc, argv);
    const char *value;
    for (const char *a; (a = fin_cli_next(&cli));) {
        if (fin_cli_standard(&cli, a))
            continue;
        else if (!strcmp(a, "-o"))
            fin_cli_value(&cli, &ctrl->output, " needs a value");
        else if (!strcmp(a, "-c"))
            fin_cli_value(&cli, &ctrl->config, " needs a value");
        else if (!strcmp(a, "--set")) {
            if (fin_cli_value(&cli, &value, " needs a value") &&
                !fin_cli_add_set(ctrl->sets, &ctrl->n_sets, MAX_SETS, value))
                fin_cli_error(&cli, "too many --set options (at most %d)", MAX_SETS);
        } else if (!strcmp(a, "tc1") || !strcmp(a, "tc2") || !strcmp(a, "tc3")) {
            if (ctrl->test_case)
                fin_cli_error(&cli, "more than one test case given");
            ctrl->test_case = a[2] - '0';
        } else
            fin_cli_error(&cli, "unknown argument '%s' (see --help)", a);
    }
    ctrl->help = cli.help;
    ctrl->verbosity = cli.verbosity;
    if (!ctrl->help) {
        if (!ctrl->test_case)
            fin_cli_error(&cli, "which test case? give tc1, tc2 or tc3");
        if (!ctrl->output)
            fin_cli_error(&cli, "no output folder (-o CASE_DIR)");
    }
    return fin_cli_status(&cli);
}

/* Parameters: the case's built-in defaults, overridden by what the config sets. */
static void params_from_config(const fin_config *cfg, fin_synth_params *p)
{
#define OVERRIDE_REAL(key, field)                                                                  \
    if (fin_config_is_set(cfg, "case", key))                                                       \
        p->field = fin_config_real(cfg, "case", key);
#define OVERRIDE_INT(key, field)                                                                   \
    if (fin_config_is_set(cfg, "case", key))                                                       \
        p->field = (int)fin_config_int(cfg, "case", key);
    OVERRIDE_INT("curve_points", curve_points)
    OVERRIDE_REAL("radius", radius)
    OVERRIDE_REAL("orifice_radius", orifice_radius)
    if (fin_config_is_set(cfg, "case", "leaflet_span"))
        p->half_span = 0.5 * fin_config_real(cfg, "case", "leaflet_span");
    OVERRIDE_REAL("leaflet_height", leaflet_height)
    OVERRIDE_REAL("commissural_diameter", cc_diameter)
    OVERRIDE_REAL("septal_lateral_diameter", sl_diameter)
    OVERRIDE_REAL("anterior_depth", anterior_depth)
    OVERRIDE_REAL("annular_height_ratio", saddle_ratio)
    OVERRIDE_REAL("anterior_height", anterior_height)
    OVERRIDE_REAL("posterior_height", posterior_height)
    OVERRIDE_REAL("commissure_height", commissure_height)
    OVERRIDE_REAL("leaflet_tilt", tilt)
    OVERRIDE_REAL("papillary_depth", papillary_depth)
    OVERRIDE_REAL("papillary_radius", papillary_radius)
    OVERRIDE_REAL("papillary_offset", papillary_offset)
    OVERRIDE_INT("chordae_count", chordae)
    OVERRIDE_REAL("chordae_closed_depth", chordae_closed_depth)
#undef OVERRIDE_REAL
#undef OVERRIDE_INT
}

/* Record the dimensions used in the config (so a written case.ini holds them). */
static int params_to_config(fin_config *cfg, const fin_synth_params *p)
{
    char line[128];
#define PUT(fmt, value)                                                                            \
    do {                                                                                           \
        snprintf(line, sizeof line, fmt, value);                                                   \
        FIN_CALL(fin_config_set(cfg, line));                                                       \
    } while (0)
    PUT("case.kind=tc%d", p->test_case);
    PUT("case.curve_points=%d", p->curve_points);
    if (p->test_case == 1) {
        PUT("case.radius=%.17g mm", p->radius);
    } else if (p->test_case == 2) {
        PUT("case.orifice_radius=%.17g mm", p->orifice_radius);
        PUT("case.leaflet_span=%.17g rad", 2 * p->half_span);
        PUT("case.leaflet_height=%.17g mm", p->leaflet_height);
    } else {
        PUT("case.commissural_diameter=%.17g mm", p->cc_diameter);
        PUT("case.septal_lateral_diameter=%.17g mm", p->sl_diameter);
        PUT("case.anterior_depth=%.17g mm", p->anterior_depth);
        PUT("case.annular_height_ratio=%.17g", p->saddle_ratio);
        PUT("case.anterior_height=%.17g mm", p->anterior_height);
        PUT("case.posterior_height=%.17g mm", p->posterior_height);
        PUT("case.commissure_height=%.17g mm", p->commissure_height);
        PUT("case.papillary_offset=%.17g mm", p->papillary_offset);
    }
    if (p->test_case != 1) {
        PUT("case.leaflet_tilt=%.17g rad", p->tilt);
        PUT("case.papillary_depth=%.17g mm", p->papillary_depth);
        PUT("case.papillary_radius=%.17g mm", p->papillary_radius);
        PUT("case.chordae_count=%d", p->chordae);
        PUT("case.chordae_closed_depth=%.17g mm", p->chordae_closed_depth);
    }
#undef PUT
    return FIN_OK;
}

/* The [case] file names of a synthetic case, where the config does not give them
 * (the schema's defaults are a SlicerHeart export's names). */
static int set_case_files(fin_config *cfg, int tc)
{
    static const char *const keys[] = {"annulus", "free_edge", "commissures", "free_edge_commissures",
                                       "systolic_annulus", "systolic_commissures", "mesh", "medial_surface"};
    static const char *const names[3][8] = {
        {"boundary.mrk.json", "", "", "", "", "", "", ""},
        {"annulus_1.mrk.json,annulus_2.mrk.json", "free_edge_1.mrk.json,free_edge_2.mrk.json", "", "", "", "",
         "", ""},
        {"annulus.mrk.json", "free_edge.mrk.json", "commissures.mrk.json", "commissures_free_edge.mrk.json", "",
         "", "", ""}};
    char line[160];
    for (int k = 0; k < 8; k++) {
        if (fin_config_is_set(cfg, "case", keys[k]))
            continue;
        snprintf(line, sizeof line, "case.%s=%s", keys[k], names[tc - 1][k]);
        FIN_CALL(fin_config_set(cfg, line));
    }
    return FIN_OK;
}

typedef struct written_list {
    size_t count;
    char *paths[MAX_WRITTEN];
} written_list;

/* CASE_DIR/name (name taken without any folder the config put before it). */
static char *case_path(const char *folder, const char *name)
{
    const char *slash = strrchr(name, '/');
    if (slash)
        name = slash + 1;
    size_t n = strlen(folder) + strlen(name) + 2;
    char *path = fin_malloc(n);
    if (path)
        snprintf(path, n, "%s/%s", folder, name);
    return path;
}

static int remember(written_list *w, char *path)
{
    if (w->count >= MAX_WRITTEN) {
        fin_free(path);
        return fin_error(FIN_ERR_INTERNAL, "too many output files");
    }
    w->paths[w->count++] = path;
    return FIN_OK;
}

/* Commit @p f and keep its path in @p w, which takes *path over (*path = NULL). */
static int commit_case_file(fin_atomic_file *f, char **path, written_list *w)
{
    FIN_CALL(fin_atomic_commit(f));
    char *kept = *path;
    *path = NULL;
    return remember(w, kept);
}

static int write_markup(const char *folder, const char *name, enum fin_markup_type type,
                        const char *markup_name, size_t n, const double *points,
                        const char *const *labels, written_list *w)
{
    fin_markup *m = NULL;
    char *path = case_path(folder, name);
    if (!path)
        return fin_error(FIN_ERR_MEMORY, "out of memory for a file name");
    int status = fin_markup_create(type, markup_name, n, points, labels, &m);
    if (status == FIN_OK)
        status = fin_markup_write(m, path);
    fin_markup_destroy(&m);
    if (status != FIN_OK) {
        fin_free(path);
        return status;
    }
    fin_verbose("wrote %s", path);
    return remember(w, path);
}

static int write_json(const char *folder, const char *name, json_t *root, written_list *w)
{
    char *path = case_path(folder, name);
    fin_atomic_file f = {0};
    int status = FIN_OK;
    if (!path)
        return fin_error(FIN_ERR_MEMORY, "out of memory for a file name");
    FIN_TRY(fin_atomic_open(path, &f));
    if (json_dumpf(root, f.stream, JSON_INDENT(2) | JSON_PRESERVE_ORDER | JSON_REAL_PRECISION(17)) != 0 ||
        fputc('\n', f.stream) == EOF)
        FIN_TRY(fin_error(FIN_ERR_IO, "%s: write failed", path));
    FIN_TRY(commit_case_file(&f, &path, w));
cleanup:
    if (status != FIN_OK)
        fin_atomic_abort(&f);
    fin_free(path);
    return status;
}

/* case.ini: the config file copied as it is, or the settings written out. */
static int write_case_ini(const char *folder, const synth_ctrl *ctrl, const fin_config *cfg,
                          written_list *w)
{
    int status = FIN_OK;
    char *path = case_path(folder, "case.ini"), *text = NULL;
    size_t size = 0;
    fin_atomic_file f = {0};
    if (!path)
        return fin_error(FIN_ERR_MEMORY, "out of memory for a file name");
    FIN_TRY(fin_atomic_open(path, &f));
    if (ctrl->config && ctrl->n_sets == 0) {
        FIN_TRY(fin_file_read_all(ctrl->config, &text, &size));
        if (fwrite(text, 1, size, f.stream) != size)
            FIN_TRY(fin_error(FIN_ERR_IO, "%s: write failed", path));
    } else {
        fprintf(f.stream, "# case.ini written by " PROGRAM " tc%d%s%s (values in internal units: mm, MPa, N, s, rad)\n",
                ctrl->test_case, ctrl->config ? " from " : "", ctrl->config ? ctrl->config : "");
        fin_config_write(cfg, f.stream, 1);
    }
    FIN_TRY(commit_case_file(&f, &path, w));
cleanup:
    if (status != FIN_OK)
        fin_atomic_abort(&f);
    fin_free(path);
    fin_free(text);
    return status;
}

static int run(const synth_ctrl *ctrl)
{
    int status = FIN_OK;
    double start = fin_wall_seconds();
    fin_config *cfg = NULL;
    fin_synth_case *sc = NULL;
    fin_file_list names = {0};
    json_t *chordae = NULL, *info = NULL;
    written_list written = {0};
    const char *folder = ctrl->output;
    fin_synth_params p;
    FIN_TRY(fin_config_load(ctrl->config, ctrl->n_sets, ctrl->sets, &cfg));
    if (ctrl->config && fin_config_is_set(cfg, "case", "kind")) {
        char want[8];
        snprintf(want, sizeof want, "tc%d", ctrl->test_case);
        if (strcmp(fin_config_string(cfg, "case", "kind"), want) != 0)
            FIN_TRY(fin_error(FIN_ERR_USAGE, "%s: [case] kind is %s, but %s was asked for", ctrl->config,
                              fin_config_string(cfg, "case", "kind"), want));
    }
    FIN_TRY(set_case_files(cfg, ctrl->test_case));
    FIN_TRY(fin_synth_params_default(ctrl->test_case, &p));
    params_from_config(cfg, &p);
    FIN_TRY(params_to_config(cfg, &p));
    FIN_TRY(fin_synth_build(&p, &sc));
    FIN_TRY(fin_make_folder(folder));

    /* Curves: names relative to the case folder (only the base name is used). */
    FIN_TRY(fin_config_file_list(cfg, "case", "annulus", &names));
    if (names.count != sc->n_pairs)
        FIN_TRY(fin_error(FIN_ERR_USAGE, "[case] annulus names %zu file(s); tc%d has %zu annulus curve(s)",
                          names.count, ctrl->test_case, sc->n_pairs));
    for (size_t l = 0; l < sc->n_pairs; l++)
        FIN_TRY(write_markup(folder, names.names[l],
                             sc->annulus[l].closed ? FIN_MARKUP_CLOSED_CURVE : FIN_MARKUP_CURVE,
                             sc->annulus[l].name, sc->annulus[l].n, sc->annulus[l].points, NULL, &written));
    fin_file_list_clear(&names);
    if (ctrl->test_case != 1) {
        FIN_TRY(fin_config_file_list(cfg, "case", "free_edge", &names));
        if (names.count != sc->n_pairs)
            FIN_TRY(fin_error(FIN_ERR_USAGE, "[case] free_edge names %zu file(s); tc%d has %zu free edge(s)",
                              names.count, ctrl->test_case, sc->n_pairs));
        for (size_t l = 0; l < sc->n_pairs; l++)
            FIN_TRY(write_markup(folder, names.names[l],
                                 sc->free_edge[l].closed ? FIN_MARKUP_CLOSED_CURVE : FIN_MARKUP_CURVE,
                                 sc->free_edge[l].name, sc->free_edge[l].n, sc->free_edge[l].points,
                                 NULL, &written));
        fin_file_list_clear(&names);
        const char *tip_labels[2] = {ctrl->test_case == 3 ? "PM" : "P1", ctrl->test_case == 3 ? "AL" : "P2"};
        FIN_TRY(write_markup(folder, fin_config_string(cfg, "chordae", "papillary_points"),
                             FIN_MARKUP_POINT_LIST, "papillary", sc->n_tips, sc->tips, tip_labels, &written));
    }
    if (sc->n_commissures) {
        const char *labels[2] = {sc->labels[0], sc->labels[1]};
        FIN_TRY(write_markup(folder, fin_config_string(cfg, "case", "commissures"), FIN_MARKUP_POINT_LIST,
                             "commissures", sc->n_commissures, sc->commissures, labels, &written));
        FIN_TRY(write_markup(folder, fin_config_string(cfg, "case", "free_edge_commissures"),
                             FIN_MARKUP_POINT_LIST, "commissures_free_edge", sc->n_commissures,
                             sc->commissures_free_edge, labels, &written));
    }
    if (sc->n_chordae) {
        json_t *tips = json_array(), *list = json_array();
        chordae = json_pack("{s:s, s:i, s:s, s:s, s:s, s:o, s:o}", "format", "finesse-chordae", "version", 1,
                            "units", "mm", "frame", "LPS", "rule",
                            "each chord joins the free-edge node of the mesh nearest to its insertion "
                            "point to its papillary tip; the force law is [chordae] of case.ini",
                            "papillary_tips", tips, "chordae", list);
        if (!chordae)
            FIN_TRY(fin_error(FIN_ERR_MEMORY, "out of memory for the chordae JSON"));
        for (size_t t = 0; t < sc->n_tips; t++)
            json_array_append_new(tips, json_pack("{s:s, s:[f,f,f]}", "label",
                                                  ctrl->test_case == 3 ? (t ? "AL" : "PM") : (t ? "P2" : "P1"),
                                                  "position", sc->tips[3 * t], sc->tips[3 * t + 1],
                                                  sc->tips[3 * t + 2]));
        for (size_t c = 0; c < sc->n_chordae; c++)
            json_array_append_new(list, json_pack("{s:[f,f,f], s:i, s:f}", "insertion", sc->insertions[3 * c],
                                                  sc->insertions[3 * c + 1], sc->insertions[3 * c + 2],
                                                  "tip", sc->chord_tip[c], "rest_length", sc->rest_length[c]));
        FIN_TRY(write_json(folder, fin_config_string(cfg, "case", "chordae"), chordae, &written));
    }
    info = json_pack("{s:s, s:i, s:o, s:I, s:I, s:I, s:f}", "program", PROGRAM, "test_case", ctrl->test_case,
                     "settings", fin_config_to_json(cfg), "curves", (json_int_t)sc->n_pairs, "commissures",
                     (json_int_t)sc->n_commissures, "chordae", (json_int_t)sc->n_chordae, "wall_time_s",
                     fin_wall_seconds() - start);
    if (!info)
        FIN_TRY(fin_error(FIN_ERR_MEMORY, "out of memory for synth.json"));
    FIN_TRY(write_json(folder, "synth.json", info, &written));
    FIN_TRY(write_case_ini(folder, ctrl, cfg, &written));
    fin_info("tc%d: wrote %zu files into %s (%zu curve pair(s), %zu commissures, %zu chordae)",
             ctrl->test_case, written.count, folder, sc->n_pairs, sc->n_commissures, sc->n_chordae);
cleanup:
    for (size_t i = 0; i < written.count; i++) {
        if (status != FIN_OK)
            unlink(written.paths[i]);
        fin_free(written.paths[i]);
    }
    fin_file_list_clear(&names);
    json_decref(chordae);
    json_decref(info);
    fin_synth_destroy(&sc);
    fin_config_destroy(&cfg);
    return status;
}

int main(int argc, char **argv)
{
    synth_ctrl ctrl = {0};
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
