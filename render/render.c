/* render.c: finesse-render, off-screen figures of meshes and results (PNG).
 *
 *   finesse-render MESH -o OUT.png [--field NAME[,NAME...]] [--view V[,V...]]
 *                  [--size WxH] [--range MIN:MAX] [--colormap viridis|diverging] [--unit TEXT]
 *                  [--target SURFACE] [--edges] [--outline TAG,...] [--title TEXT]
 *                  [--deformed | --reference] [--no-colorbar] [--supersample N] [--repeat N]
 *
 * MESH and SURFACE in any format fin_mesh_read knows (.vtkhdf, .vtk, .vtp,
 * .stl, .ply).  V is atrial, ventricular, side, side2 or all (the 2x2 panel).
 * Several fields or views make one figure each, in one process (one GL
 * context: the shader JIT is paid once): OUT.png becomes OUT-<field>.png,
 * OUT-<view>.png or OUT-<field>-<view>.png (characters other than letters,
 * digits, '.', '_' and '-' in a field name become '_').  Every figure is
 * checked before any is drawn, and all are written to temporary names and
 * renamed into place at the end, so a failure leaves none of them.  The
 * figure library is render/figure.c; this file parses, runs and cleans up.
 * The mesh is drawn deformed (X + "displacement") when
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

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <time.h>

static void usage(FILE *stream)
{
    fputs("usage: finesse-render MESH -o OUT.png [options]\n"
          "\n"
          "  -o, --output OUT.png   the figure (RGB PNG, written atomically)\n"
          "  --field NAME[,NAME..]  colour by a point or cell array (vectors by magnitude);\n"
          "                         without it the surface is drawn plain; several: one figure\n"
          "                         each, OUT-<field>.png\n"
          "  --view V[,V..]         atrial (default), ventricular, side, side2, or all (2x2 panel);\n"
          "                         several: one figure each, OUT-<view>.png (OUT-<field>-<view>.png)\n"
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

/** A comma-separated option value split in place. */
struct list {
    char *text;                /* owned copy of the value */
    const char **items;        /* pointers into text */
    size_t count;
};

/** What the command line asks for. */
struct control {
    const char *input;
    const char *output;
    const char *target_path;
    struct list outlines;      /* --outline */
    struct list fields;        /* --field; count 0: plain surface */
    struct list views;         /* --view; count 0: render.view (atrial) */
    enum fin_render_view *view_ids; /* parsed views.items */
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

static void list_free(struct list *l)
{
    fin_free(l->text);
    fin_free(l->items);
    l->text = NULL;
    l->items = NULL;
    l->count = 0;
}

/* Split "a,b,c" in place into l (a repeated option replaces the earlier value); an
 * empty item is a usage error naming the option. */
static int split_list(struct list *l, const char *text, const char *option)
{
    list_free(l);
    l->text = fin_strdup(text);
    size_t n = 1;
    for (const char *p = text; *p; p++)
        n += *p == ',';
    l->items = fin_calloc(n, sizeof *l->items);
    if (!l->text || !l->items)
        return fin_error(FIN_ERR_MEMORY, "out of memory for %s", option);
    char *p = l->text;
    for (size_t i = 0; i < n; i++) {
        char *comma = strchr(p, ',');
        if (comma)
            *comma = '\0';
        if (!*p)
            return fin_error(FIN_ERR_USAGE, "%s %s: empty name in the list", option, text);
        for (size_t j = 0; j < l->count; j++)
            if (strcmp(l->items[j], p) == 0)
                return fin_error(FIN_ERR_USAGE, "%s %s: '%s' is listed twice", option, text, p);
        l->items[l->count++] = p;
        p = comma ? comma + 1 : p;
    }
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
            int s = split_list(&c->fields, value, "--field");
            if (s == FIN_ERR_MEMORY)
                return 1;
            cli.errors += s != FIN_OK;
        } else if (strcmp(name, "--view") == 0) {
            int s = split_list(&c->views, value, "--view");
            if (s == FIN_ERR_MEMORY)
                return 1;
            fin_free(c->view_ids);
            c->view_ids = s == FIN_OK ? fin_calloc(c->views.count, sizeof *c->view_ids) : NULL;
            if (s == FIN_OK && !c->view_ids)
                return 1;
            for (size_t i = 0; s == FIN_OK && i < c->views.count; i++)
                s = fin_render_view_parse(c->views.items[i], &c->view_ids[i]);
            if (s != FIN_OK)
                c->views.count = 0;
            cli.errors += s != FIN_OK;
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
            int s = split_list(&c->outlines, value, "--outline");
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
    c->render.outlines = c->outlines.items;
    c->render.n_outlines = c->outlines.count;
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
static char *metadata_text(const struct control *c, const fin_render_options *r, const fin_mesh *mesh,
                           const fin_render_info *info)
{
    json_t *root = json_object(), *settings = json_object(), *outlines = json_array();
    for (size_t i = 0; i < c->outlines.count; i++)
        json_array_append_new(outlines, json_string(c->outlines.items[i]));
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

/* The file of figure (field f, view v): OUT.png itself for a single figure, else
 * OUT-<field>.png, OUT-<view>.png or OUT-<field>-<view>.png (OUT without ".png"). */
static char *figure_path(const struct control *c, size_t f, size_t v)
{
    size_t n_fields = c->fields.count, n_views = c->views.count;
    if (n_fields <= 1 && n_views <= 1)
        return fin_strdup(c->output);
    size_t base = strlen(c->output);
    if (base >= 4 && strcasecmp(c->output + base - 4, ".png") == 0)
        base -= 4;
    const char *field = n_fields > 1 ? c->fields.items[f] : "";
    const char *view = n_views > 1 ? c->views.items[v] : "";
    size_t size = base + strlen(field) + strlen(view) + 8;
    char *path = fin_malloc(size);
    if (!path)
        return NULL;
    snprintf(path, size, "%.*s%s%s%s%s.png", (int)base, c->output, field[0] ? "-" : "", field,
             view[0] ? "-" : "", view);
    /* a field name can hold anything: keep the suffix a plain file name */
    for (char *p = path + base; *p && p < path + size - 4; p++)
        if (!(isalnum((unsigned char)*p) || *p == '.' || *p == '_' || *p == '-'))
            *p = '_';
    return path;
}

static int run(struct control *c)
{
    int status = FIN_OK;
    fin_mesh *mesh = NULL, *target = NULL;
    fin_renderer *renderer = NULL;
    fin_image *image = NULL;
    char *meta = NULL;
    size_t n_fields = c->fields.count ? c->fields.count : 1;
    size_t n_views = c->views.count ? c->views.count : 1;
    size_t n_figures = n_fields * n_views;
    char **paths = fin_calloc(n_figures, sizeof *paths);
    fin_atomic_file *files = fin_calloc(n_figures, sizeof *files);
    double start = now();
    if (!paths || !files) {
        status = fin_error(FIN_ERR_MEMORY, "out of memory for %zu figures", n_figures);
        goto cleanup;
    }

    FIN_TRY(fin_mesh_read(c->input, &mesh));
    if (c->target_path) {
        FIN_TRY(fin_mesh_read(c->target_path, &target));
        c->render.target = target;
    }
    double loaded = now();
    fin_verbose("read %s: %zu points, %zu cells (%.3f s)", c->input, mesh->n_points, mesh->n_cells,
                loaded - start);
    /* every figure is checked before any is drawn */
    for (size_t i = 0; i < n_figures; i++) {
        fin_render_options o = c->render;
        o.field = c->fields.count ? c->fields.items[i / n_views] : NULL;
        o.view = c->views.count ? c->view_ids[i % n_views] : o.view;
        FIN_TRY(fin_render_check(mesh, &o));
        paths[i] = figure_path(c, i / n_views, i % n_views);
        if (!paths[i]) {
            status = fin_error(FIN_ERR_MEMORY, "out of memory for file names");
            goto cleanup;
        }
        for (size_t j = 0; j < i; j++)
            if (strcmp(paths[i], paths[j]) == 0) {
                status = fin_error(FIN_ERR_USAGE, "fields '%s' and '%s' would both be written to %s",
                                   c->fields.items[j / n_views], c->fields.items[i / n_views], paths[i]);
                goto cleanup;
            }
    }
    FIN_TRY(fin_renderer_create(&renderer));
    int repeat = c->repeat > 0 ? c->repeat : 1;
    for (int k = 0; k < repeat; k++) {
        for (size_t i = 0; i < n_figures; i++) {
            fin_render_options o = c->render;
            o.field = c->fields.count ? c->fields.items[i / n_views] : NULL;
            o.view = c->views.count ? c->view_ids[i % n_views] : o.view;
            fin_render_info info;
            double t0 = now(), c0 = cpu_now();
            FIN_TRY(fin_render_figure(renderer, mesh, &o, &image, &info));
            double t1 = now();
            free(meta); /* from jansson */
            meta = metadata_text(c, &o, mesh, &info);
            if (!meta) {
                status = fin_error(FIN_ERR_MEMORY, "out of memory for the PNG metadata");
                goto cleanup;
            }
            const char *text[] = {"Software", "finesse-render", "Source", c->input,
                                  "finesse", meta, o.title ? "Title" : NULL, o.title,
                                  NULL};
            fin_atomic_abort(&files[i]); /* the previous repetition's */
            FIN_TRY(fin_png_write_uncommitted(image, paths[i], text, &files[i]));
            double t2 = now();
            fin_image_destroy(&image);
            if (repeat > 1)
                fin_info("frame %zu: %.4f s (figure %.4f s, PNG %.4f s; CPU %.4f s)",
                         (size_t)k * n_figures + i + 1, t2 - t0, t1 - t0, t2 - t1, cpu_now() - c0);
            if (k == 0)
                fin_info("%s (%dx%d, %s view, %zu triangles%s%s) in %.3f s", paths[i], o.width,
                         o.height, fin_render_view_name(o.view), info.n_triangles,
                         o.field ? ", field " : "", o.field ? o.field : "", t2 - t0);
        }
    }
    for (size_t i = 0; i < n_figures; i++)
        FIN_TRY(fin_atomic_commit(&files[i]));
    fin_info("wrote %zu figure%s in %.3f s", n_figures, n_figures > 1 ? "s" : "", now() - start);
cleanup:
    if (files)
        for (size_t i = 0; i < n_figures; i++)
            fin_atomic_abort(&files[i]);
    if (paths)
        for (size_t i = 0; i < n_figures; i++)
            fin_free(paths[i]);
    fin_free(paths);
    fin_free(files);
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
    /* keep large freed blocks in the heap for reuse (glibc would return them to the
     * kernel and fault them in again, page by page, on the next figure: Mesa's draw
     * buffers of an indexed 10^5-triangle draw cost ~6000 page faults, ~50 ms a figure,
     * and the first figure reuses what reading the mesh freed) */
    fin_alloc_keep_freed_memory((size_t)512 << 20);
    /* llvmpipe unless the user chose a driver (softpipe draws lines and silhouettes differently) */
    setenv("GALLIUM_DRIVER", "llvmpipe", 0);
    int code = parse(argc, argv, &control);
    if (code == 0) {
        code = fin_cli_exit_code(run(&control));
    } else if (code < 0) {
        code = 0;
    }
    list_free(&control.outlines);
    list_free(&control.fields);
    list_free(&control.views);
    fin_free(control.view_ids);
    return code;
}
