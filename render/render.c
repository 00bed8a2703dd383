/* render.c: finesse-render, off-screen figures of meshes and results (PNG).
 *
 *   finesse-render MESH -o OUT.png [--field NAME] [--view atrial|ventricular|side|side2|all]
 *                  [--size WxH] [--range MIN:MAX] [--colormap viridis|diverging] [--unit TEXT]
 *                  [--target SURFACE] [--edges] [--outline TAG,...] [--title TEXT]
 *                  [--deformed | --reference] [--no-colorbar] [--supersample N] [--repeat N]
 *
 * MESH and SURFACE in any format fin_mesh_read knows (.vtkhdf, .vtk, .vtp,
 * .stl, .ply).  The figure library is render/figure.c; this file parses,
 * runs and cleans up.  The mesh is drawn deformed (X + "displacement") when
 * it has a displacement, unless --reference; --deformed insists on it.
 *
 * Output metadata: PNG text chunks "Software", "Title", "Source" and
 * "finesse" (JSON: settings, counts, the colour range, the input's metadata),
 * without wall time so that the same input gives the same bytes; the wall
 * time is printed (fin_info).  --repeat N renders N times in one process and
 * prints each frame's time: the first includes llvmpipe's shader JIT.
 *
 * Exit status: 0 ok, 1 runtime failure (unreadable input, unwritable output),
 * 2 bad usage (options, or a field/tag the mesh does not have).
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#include "cli.h"
#include "figure.h"
#include "log.h"
#include "png_out.h"
#include "surface_io.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static void usage(FILE *stream)
{
    fputs("usage: finesse-render MESH -o OUT.png [options]\n"
          "\n"
          "  -o, --output OUT.png   the figure (RGB PNG, written atomically)\n"
          "  --field NAME           colour by a point or cell array (vectors by magnitude);\n"
          "                         without it the surface is drawn plain\n"
          "  --view V               atrial (default), ventricular, side, side2, or all (2x2 panel)\n"
          "  --size WxH             pixels (default 1600x1200)\n"
          "  --range MIN:MAX        fixed colour range (default: the field's min..max)\n"
          "  --colormap NAME        viridis (default) or diverging (blue-white-red)\n"
          "  --unit TEXT            unit on the colorbar (default: metadata or known field)\n"
          "  --target SURFACE       draw a surface semi-transparently over the mesh\n"
          "  --edges                draw element edges\n"
          "  --outline TAG,...      outline regions (cell/point arrays or cell sets, e.g. commissure,belly)\n"
          "  --title TEXT           title above the figure\n"
          "  --deformed             draw X + displacement (error if there is none)\n"
          "  --reference            draw the reference configuration X\n"
          "                         (default: deformed when \"displacement\" exists)\n"
          "  --no-colorbar          no colorbar\n"
          "  --supersample N        antialiasing factor 1..4 (default 2)\n"
          "  --repeat N             render N times and print each frame's time (benchmarks)\n"
          "  -v, -q                 more or less output;  -h, --help  this text\n",
          stream);
}

/** What the command line asks for. */
struct control {
    const char *input;
    const char *output;
    const char *target_path;
    char *outline_text;        /* owned copy of --outline, split in place */
    const char **outlines;     /* pointers into outline_text */
    size_t n_outlines;
    int repeat;
    fin_render_options render;
};

static int parse_int(const char *text, int *out)
{
    char *end;
    errno = 0;
    long v = strtol(text, &end, 10);
    if (errno || end == text || *end || v < -2147483647L || v > 2147483647L)
        return 0;
    *out = (int)v;
    return 1;
}

static int parse_size(const char *text, int *w, int *h)
{
    char *end;
    errno = 0;
    long a = strtol(text, &end, 10);
    if (errno || end == text || (*end != 'x' && *end != 'X'))
        return 0;
    const char *second = end + 1;
    long b = strtol(second, &end, 10);
    if (errno || end == second || *end || a < 0 || b < 0 || a > 100000 || b > 100000)
        return 0;
    *w = (int)a;
    *h = (int)b;
    return 1;
}

static int parse_range(const char *text, double *lo, double *hi)
{
    char *end;
    const char *colon = strchr(text, ':');
    if (!colon)
        return 0;
    errno = 0;
    *lo = strtod(text, &end);
    if (errno || end != colon)
        return 0;
    *hi = strtod(colon + 1, &end);
    if (errno || end == colon + 1 || *end)
        return 0;
    return isfinite(*lo) && isfinite(*hi) && *lo < *hi;
}

/* Split "a,b,c" in place into control->outlines. */
static int split_outlines(struct control *c, const char *text)
{
    fin_free(c->outline_text);
    fin_free(c->outlines);
    c->outlines = NULL;
    c->n_outlines = 0;
    c->outline_text = fin_strdup(text);
    size_t n = 1;
    for (const char *p = text; *p; p++)
        n += *p == ',';
    c->outlines = fin_calloc(n, sizeof *c->outlines);
    if (!c->outline_text || !c->outlines)
        return fin_error(FIN_ERR_MEMORY, "out of memory for --outline");
    for (char *save = NULL, *tok = strtok_r(c->outline_text, ",", &save); tok;
         tok = strtok_r(NULL, ",", &save))
        c->outlines[c->n_outlines++] = tok;
    if (c->n_outlines == 0)
        return fin_error(FIN_ERR_USAGE, "--outline needs at least one tag name");
    return FIN_OK;
}

/* Parse the command line, reporting every bad option; 0 ok, 2 bad usage, -1 help printed. */
static int parse(int argc, char **argv, struct control *c)
{
    fin_cli cli;
    fin_cli_init(&cli, "finesse-render", argc, argv);
    fin_render_options *r = &c->render;
    for (const char *a; (a = fin_cli_next(&cli));) {
        /* options with a value: --name VALUE or --name=VALUE */
        static const char *const valued[] = {"-o", "--output", "--field", "--view", "--size", "--range",
                                             "--colormap", "--unit", "--target", "--outline", "--title",
                                             "--supersample", "--repeat"};
        const char *value = NULL;
        const char *name = a;
        char name_buf[32];
        const char *eq = strncmp(a, "--", 2) == 0 ? strchr(a, '=') : NULL;
        if (eq && (size_t)(eq - a) < sizeof name_buf) {
            memcpy(name_buf, a, (size_t)(eq - a));
            name_buf[eq - a] = '\0';
            name = name_buf;
            value = eq + 1;
        }
        int takes_value = 0;
        for (size_t k = 0; k < sizeof valued / sizeof valued[0]; k++)
            takes_value |= strcmp(name, valued[k]) == 0;
        if (takes_value && !value && !fin_cli_value(&cli, &value, " needs a value (see -h)"))
            continue;
        if (strcmp(name, "-h") == 0 || strcmp(name, "--help") == 0) {
            usage(stdout);
            return -1;
        } else if (strcmp(name, "-v") == 0) {
            fin_log_set_verbosity(FIN_VERBOSE);
        } else if (strcmp(name, "-q") == 0) {
            fin_log_set_verbosity(FIN_QUIET);
        } else if (strcmp(name, "-o") == 0 || strcmp(name, "--output") == 0) {
            c->output = value;
        } else if (strcmp(name, "--field") == 0) {
            r->field = value;
        } else if (strcmp(name, "--view") == 0) {
            cli.errors += fin_render_view_parse(value, &r->view) != FIN_OK;
        } else if (strcmp(name, "--size") == 0) {
            if (!parse_size(value, &r->width, &r->height) || r->width < 1 || r->height < 1)
                fin_cli_error(&cli, "--size %s: expected WxH with positive integers (e.g. 1600x1200)", value);
        } else if (strcmp(name, "--range") == 0) {
            if (!parse_range(value, &r->range_min, &r->range_max))
                fin_cli_error(&cli, "--range %s: expected MIN:MAX with finite MIN < MAX", value);
            r->fixed_range = 1;
        } else if (strcmp(name, "--colormap") == 0) {
            cli.errors += fin_colormap_parse(value, &r->colormap) != FIN_OK;
        } else if (strcmp(name, "--unit") == 0) {
            r->unit = value;
        } else if (strcmp(name, "--target") == 0) {
            c->target_path = value;
        } else if (strcmp(name, "--outline") == 0) {
            int s = split_outlines(c, value);
            if (s == FIN_ERR_MEMORY)
                return 1;
            cli.errors += s != FIN_OK;
        } else if (strcmp(name, "--title") == 0) {
            r->title = value;
        } else if (strcmp(name, "--supersample") == 0) {
            if (!parse_int(value, &r->supersample) || r->supersample < 1 || r->supersample > 4)
                fin_cli_error(&cli, "--supersample %s: expected 1, 2, 3 or 4", value);
        } else if (strcmp(name, "--repeat") == 0) {
            if (!parse_int(value, &c->repeat) || c->repeat < 1 || c->repeat > 1000)
                fin_cli_error(&cli, "--repeat %s: expected 1..1000", value);
        } else if (strcmp(name, "--edges") == 0) {
            r->edges = 1;
        } else if (strcmp(name, "--deformed") == 0) {
            r->deformed = 1;
        } else if (strcmp(name, "--reference") == 0) {
            r->deformed = 0;
        } else if (strcmp(name, "--no-colorbar") == 0) {
            r->colorbar = 0;
        } else if (fin_cli_is_option(a)) {
            fin_cli_error(&cli, "unknown option '%s' (see -h)", a);
        } else if (!c->input) {
            c->input = a;
        } else {
            fin_cli_error(&cli, "one MESH only ('%s' and '%s')", c->input, a);
        }
    }
    if (!cli.errors && !c->input)
        fin_cli_error(&cli, "no MESH given (see -h)");
    if (!cli.errors && !c->output)
        fin_cli_error(&cli, "no output: name the PNG with -o OUT.png");
    c->render.outlines = c->outlines;
    c->render.n_outlines = c->n_outlines;
    return cli.errors ? 2 : 0;
}

static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* CPU time of the process, all threads (llvmpipe's included), s. */
static double cpu_now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* The "finesse" PNG text: settings, counts, range and the input's metadata (JSON, sorted keys). */
static char *metadata_text(const struct control *c, const fin_mesh *mesh, const fin_render_info *info)
{
    const fin_render_options *r = &c->render;
    json_t *root = json_object(), *settings = json_object(), *outlines = json_array();
    for (size_t i = 0; i < c->n_outlines; i++)
        json_array_append_new(outlines, json_string(c->outlines[i]));
    json_object_set_new(settings, "input", json_string(c->input));
    json_object_set_new(settings, "field", r->field ? json_string(r->field) : json_null());
    json_object_set_new(settings, "view", json_string(fin_render_view_name(r->view)));
    json_object_set_new(settings, "width", json_integer(r->width));
    json_object_set_new(settings, "height", json_integer(r->height));
    json_object_set_new(settings, "colormap", json_string(fin_colormap_name(r->colormap)));
    json_object_set_new(settings, "fixed_range", json_boolean(r->fixed_range));
    json_object_set_new(settings, "target", c->target_path ? json_string(c->target_path) : json_null());
    json_object_set_new(settings, "edges", json_boolean(r->edges));
    json_object_set_new(settings, "outlines", outlines);
    json_object_set_new(settings, "title", r->title ? json_string(r->title) : json_null());
    json_object_set_new(settings, "deformed", json_boolean(info->deformed));
    json_object_set_new(settings, "supersample", json_integer(r->supersample));
    json_object_set_new(root, "stage", json_string("render"));
    json_object_set_new(root, "settings", settings);
    json_object_set_new(root, "triangles", json_integer((json_int_t)info->n_triangles));
    json_object_set_new(root, "panels", json_integer((json_int_t)info->n_panels));
    if (r->field) {
        json_t *range = json_array();
        json_array_append_new(range, json_real(info->range_min));
        json_array_append_new(range, json_real(info->range_max));
        json_object_set_new(root, "range", range);
        json_object_set_new(root, "nonfinite_values", json_integer((json_int_t)info->n_nan));
    }
    json_object_set(root, "input_metadata", mesh->metadata);
    char *text = json_dumps(root, JSON_SORT_KEYS | JSON_COMPACT);
    json_decref(root);
    return text;
}

static int run(struct control *c)
{
    int status = FIN_OK;
    fin_mesh *mesh = NULL, *target = NULL;
    fin_renderer *renderer = NULL;
    fin_image *image = NULL;
    char *meta = NULL;
    double start = now();

    FIN_TRY(fin_mesh_read(c->input, &mesh));
    if (c->target_path) {
        FIN_TRY(fin_mesh_read(c->target_path, &target));
        c->render.target = target;
    }
    double loaded = now();
    fin_verbose("read %s: %zu points, %zu cells (%.3f s)", c->input, mesh->n_points, mesh->n_cells,
                loaded - start);
    FIN_TRY(fin_renderer_create(&renderer));
    int repeat = c->repeat > 0 ? c->repeat : 1;
    for (int k = 0; k < repeat; k++) {
        fin_render_info info;
        double t0 = now(), c0 = cpu_now();
        FIN_TRY(fin_render_figure(renderer, mesh, &c->render, &image, &info));
        double t1 = now();
        if (!meta) {
            meta = metadata_text(c, mesh, &info);
            if (!meta) {
                status = fin_error(FIN_ERR_MEMORY, "out of memory for the PNG metadata");
                goto cleanup;
            }
        }
        const char *text[] = {"Software", "finesse-render", "Source", c->input,
                              "finesse", meta, c->render.title ? "Title" : NULL, c->render.title,
                              NULL};
        FIN_TRY(fin_png_write(image, c->output, text));
        double t2 = now();
        fin_image_destroy(&image);
        if (repeat > 1)
            fin_info("frame %d: %.4f s (figure %.4f s, PNG %.4f s; CPU %.4f s)", k + 1, t2 - t0,
                     t1 - t0, t2 - t1, cpu_now() - c0);
        if (k == 0)
            fin_info("wrote %s (%dx%d, %s view, %zu triangles%s%s) in %.3f s", c->output,
                     c->render.width, c->render.height, fin_render_view_name(c->render.view),
                     info.n_triangles, c->render.field ? ", field " : "",
                     c->render.field ? c->render.field : "", t2 - start);
    }
cleanup:
    fin_image_destroy(&image);
    fin_renderer_destroy(&renderer);
    fin_mesh_destroy(&mesh);
    fin_mesh_destroy(&target);
    free(meta); /* from jansson */
    return status;
}

int main(int argc, char **argv)
{
    struct control control;
    memset(&control, 0, sizeof control);
    fin_render_options_default(&control.render);
    fin_log_init("finesse-render");
    /* llvmpipe unless the user chose a driver (softpipe draws lines and silhouettes differently) */
    setenv("GALLIUM_DRIVER", "llvmpipe", 0);
    int code = parse(argc, argv, &control);
    if (code == 0) {
        code = fin_cli_exit_code(run(&control));
    } else if (code < 0) {
        code = 0;
    }
    fin_free(control.outline_text);
    fin_free(control.outlines);
    return code;
}
