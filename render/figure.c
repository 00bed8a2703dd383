/* figure.c: scene preparation, cameras, layout, colorbar and text of finesse-render figures.
 *
 * Steps of fin_render_figure:
 *   1. positions (reference X, or X + "displacement"), triangles (quads split
 *      along 0-2), area-weighted point normals;
 *   2. the field per triangle corner: point values (interpolated before colour
 *      mapping through the 1D colormap texture) or one value per cell (flat);
 *      vectors by their Euclidean magnitude; the range fixed or min..max;
 *   3. only what the figure asks for: element edges (unique cell edges),
 *      region outlines (edges that belong to exactly one tagged cell), the
 *      target overlay;
 *   4. the annulus best-fit plane: normal = eigenvector of the smallest
 *      eigenvalue of the point covariance (cyclic Jacobi), oriented along the
 *      sum of the cell area vectors (FE normals point to the atrium);
 *   5. layout in final pixels: title band, 3D area (1 or 2x2 panels), colorbar
 *      block, outline legend band; sizes scale with the figure;
 *   6. GL draws the 3D area at supersample x size, the buffer is box-filtered
 *      into the image, then the 2D parts are drawn at the final size.
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#include "figure.h"

#include "gl_context.h"
#include "log.h"
#include "text.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

struct fin_renderer {
    fin_gl_context *context;
    fin_font *font;
};

static const unsigned char text_rgb[3] = {25, 25, 25};
static const float background_rgb[3] = {1.0f, 1.0f, 1.0f};
static const float plain_rgba[4] = {0.86f, 0.80f, 0.70f, 1.0f};  /* no field: tissue beige */
static const float nan_rgba[4] = {0.55f, 0.55f, 0.55f, 1.0f};    /* no finite value */
static const float overlay_rgba[4] = {0.70f, 0.72f, 0.78f, 0.40f}; /* target surface */
static const float edge_rgb[3] = {0.0f, 0.0f, 0.0f};
static const unsigned char outline_palette[4][3] = {
    {0, 0, 0}, {220, 20, 60}, {190, 0, 190}, {255, 140, 0}};

void fin_render_options_default(fin_render_options *o)
{
    memset(o, 0, sizeof *o);
    o->view = FIN_VIEW_ATRIAL;
    o->width = 1600;
    o->height = 1200;
    o->colormap = FIN_COLORMAP_VIRIDIS;
    o->deformed = -1;
    o->colorbar = 1;
    o->supersample = 2;
}

int fin_renderer_create(fin_renderer **out)
{
    *out = fin_calloc(1, sizeof **out);
    if (!*out)
        return fin_error(FIN_ERR_MEMORY, "out of memory for a renderer");
    return FIN_OK;
}

void fin_renderer_destroy(fin_renderer **renderer)
{
    if (!renderer || !*renderer)
        return;
    fin_gl_context_destroy(&(*renderer)->context);
    fin_font_close(&(*renderer)->font);
    fin_free(*renderer);
    *renderer = NULL;
}

static const char *const view_names[] = {"atrial", "ventricular", "side", "side2", "all"};
static const char *const view_labels[] = {"Atrial", "Ventricular", "Side", "Side 2", ""};

int fin_render_view_parse(const char *name, enum fin_render_view *out)
{
    for (int i = 0; i < 5; i++)
        if (strcmp(name, view_names[i]) == 0) {
            *out = (enum fin_render_view)i;
            return FIN_OK;
        }
    return fin_error(FIN_ERR_USAGE,
                     "unknown view '%s' (expected atrial, ventricular, side, side2 or all)", name);
}

const char *fin_render_view_name(enum fin_render_view view)
{
    return (unsigned)view < 5 ? view_names[view] : "?";
}

/* --- small vector helpers ------------------------------------------------------ */

static double dot3(const double *a, const double *b)
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static void cross3(const double *a, const double *b, double *c)
{
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}

static double normalize3(double *a)
{
    double n = sqrt(dot3(a, a));
    if (n > 0.0)
        for (int i = 0; i < 3; i++)
            a[i] /= n;
    return n;
}

/* --- ticks ------------------------------------------------------------------------ */

size_t fin_render_ticks(double lo, double hi, double *ticks, size_t capacity, int *decimals)
{
    double range = hi - lo;
    *decimals = 0;
    if (!(range > 0.0) || capacity == 0)
        return 0;
    double raw = range / 5.0;
    double magnitude = pow(10.0, floor(log10(raw)));
    double norm = raw / magnitude;
    double step = (norm < 1.5 ? 1.0 : norm < 3.0 ? 2.0 : norm < 7.0 ? 5.0 : 10.0) * magnitude;
    double first = ceil(lo / step - 1e-9) * step;
    size_t n = 0;
    for (double k = 0; n < capacity; k += 1.0) {
        double v = first + k * step;
        if (v > hi + 1e-9 * range)
            break;
        if (fabs(v) < 1e-9 * step)
            v = 0.0;
        ticks[n++] = v;
    }
    int d = (int)-floor(log10(step) + 1e-9);
    *decimals = d > 0 ? d : 0;
    return n;
}

/* Tick label text: fixed decimals, or %g-style scientific for very large/small values;
 * a typographic minus sign (U+2212). */
static void format_tick(double v, int decimals, int scientific, char *out, size_t size)
{
    char number[64];
    if (scientific)
        snprintf(number, sizeof number, "%.2e", fabs(v));
    else
        snprintf(number, sizeof number, "%.*f", decimals, fabs(v));
    snprintf(out, size, "%s%s", v < 0.0 ? "\xe2\x88\x92" : "", number);
}

/* --- edges ------------------------------------------------------------------------- */

/* Sort keys ascending: LSD radix sort by bytes, skipping the byte positions where all
 * keys agree (edge keys of a mesh with fewer than 65536 points use 4 of the 8); linear
 * time: the annulus step of a 10^5-triangle figure (2*10^5 edges) took 3 ms instead of
 * 13 ms with qsort, and the sorted keys (so the figures) are the same. */
static int sort_u64(uint64_t *keys, size_t n)
{
    if (n < 2)
        return FIN_OK;
    size_t (*count)[256] = fin_calloc(8, sizeof *count);
    uint64_t *buffer = fin_malloc(n * sizeof *buffer);
    if (!count || !buffer) {
        fin_free(count);
        fin_free(buffer);
        return fin_error(FIN_ERR_MEMORY, "out of memory for sorting %zu edges", n);
    }
    for (size_t i = 0; i < n; i++)
        for (int b = 0; b < 8; b++)
            count[b][(keys[i] >> (8 * b)) & 0xff]++;
    uint64_t *from = keys, *to = buffer;
    for (int b = 0; b < 8; b++) {
        if (count[b][(keys[0] >> (8 * b)) & 0xff] == n)
            continue; /* every key has the same byte here */
        size_t offset = 0;
        for (int v = 0; v < 256; v++) {
            size_t c = count[b][v];
            count[b][v] = offset;
            offset += c;
        }
        for (size_t i = 0; i < n; i++)
            to[count[b][(from[i] >> (8 * b)) & 0xff]++] = from[i];
        uint64_t *swap = from;
        from = to;
        to = swap;
    }
    if (from != keys)
        memcpy(keys, from, n * sizeof *keys);
    fin_free(count);
    fin_free(buffer);
    return FIN_OK;
}

/* Edge keys (min << 32 | max) of the cells with in[cell] != 0 (all cells if in is NULL), sorted. */
static int collect_edges(const fin_mesh *mesh, const unsigned char *in, uint64_t **keys, size_t *n)
{
    *keys = NULL;
    *n = 0;
    size_t total = 0;
    for (size_t c = 0; c < mesh->n_cells; c++)
        if (!in || in[c])
            total += fin_mesh_cell_size(mesh, c);
    if (total == 0)
        return FIN_OK;
    uint64_t *k = fin_malloc(total * sizeof *k);
    if (!k)
        return fin_error(FIN_ERR_MEMORY, "out of memory for %zu edges", total);
    size_t m = 0;
    for (size_t c = 0; c < mesh->n_cells; c++) {
        if (in && !in[c])
            continue;
        size_t s = fin_mesh_cell_size(mesh, c);
        const int64_t *p = fin_mesh_cell_points(mesh, c);
        for (size_t i = 0; i < s; i++) {
            uint64_t a = (uint64_t)p[i], b = (uint64_t)p[(i + 1) % s];
            k[m++] = a < b ? (a << 32 | b) : (b << 32 | a);
        }
    }
    int status = sort_u64(k, m);
    if (status != FIN_OK) {
        fin_free(k);
        return status;
    }
    *keys = k;
    *n = m;
    return FIN_OK;
}

/* Segments of the sorted edge keys that occur once (only_single) or at all (unique). */
static int edges_to_lines(const uint64_t *keys, size_t n, int only_single, const double *x,
                          fin_gl_lines *lines)
{
    size_t count = 0;
    for (size_t i = 0; i < n;) {
        size_t j = i + 1;
        while (j < n && keys[j] == keys[i])
            j++;
        if (!only_single || j - i == 1)
            count++;
        i = j;
    }
    lines->n_segments = 0;
    lines->xyz = NULL;
    if (count == 0)
        return FIN_OK;
    lines->xyz = fin_malloc(6 * count * sizeof *lines->xyz);
    if (!lines->xyz)
        return fin_error(FIN_ERR_MEMORY, "out of memory for %zu line segments", count);
    size_t s = 0;
    for (size_t i = 0; i < n;) {
        size_t j = i + 1;
        while (j < n && keys[j] == keys[i])
            j++;
        if (!only_single || j - i == 1) {
            uint64_t a = keys[i] >> 32, b = keys[i] & 0xffffffffu;
            for (int c = 0; c < 3; c++) {
                lines->xyz[6 * s + c] = (float)x[3 * a + (uint64_t)c];
                lines->xyz[6 * s + 3 + c] = (float)x[3 * b + (uint64_t)c];
            }
            s++;
        }
        i = j;
    }
    lines->n_segments = count;
    return FIN_OK;
}

/* --- surfaces -------------------------------------------------------------------------- */

/* Area-weighted point normals (unit; (0,0,1) where undefined) and the summed area vector. */
static int point_normals(size_t n_points, const double *x, const int64_t *tri, size_t n_tri,
                         double **normals, double area_vector[3])
{
    double *nrm = fin_calloc(3 * (n_points ? n_points : 1), sizeof *nrm);
    if (!nrm)
        return fin_error(FIN_ERR_MEMORY, "out of memory for normals");
    area_vector[0] = area_vector[1] = area_vector[2] = 0.0;
    for (size_t t = 0; t < n_tri; t++) {
        const double *a = x + 3 * tri[3 * t], *b = x + 3 * tri[3 * t + 1], *c = x + 3 * tri[3 * t + 2];
        double e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
        double e2[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
        double n[3];
        cross3(e1, e2, n); /* twice the area vector */
        for (int k = 0; k < 3; k++) {
            area_vector[k] += 0.5 * n[k];
            for (int v = 0; v < 3; v++)
                nrm[3 * tri[3 * t + v] + k] += n[k];
        }
    }
    for (size_t p = 0; p < n_points; p++)
        if (normalize3(nrm + 3 * p) == 0.0) {
            nrm[3 * p] = nrm[3 * p + 1] = 0.0;
            nrm[3 * p + 2] = 1.0;
        }
    *normals = nrm;
    return FIN_OK;
}

static void surface_free(fin_gl_surface *s)
{
    fin_free(s->xyz);
    fin_free(s->normal);
    fin_free(s->texcoord);
    fin_free(s->index);
    memset(s, 0, sizeof *s);
}

static int surface_alloc(fin_gl_surface *s, size_t n_vertices, int textured, const float rgba[4])
{
    memset(s, 0, sizeof *s);
    memcpy(s->rgba, rgba, sizeof s->rgba);
    if (n_vertices == 0)
        return FIN_OK;
    s->xyz = fin_malloc(3 * n_vertices * sizeof *s->xyz);
    s->normal = fin_malloc(3 * n_vertices * sizeof *s->normal);
    if (textured)
        s->texcoord = fin_malloc(n_vertices * sizeof *s->texcoord);
    if (!s->xyz || !s->normal || (textured && !s->texcoord)) {
        surface_free(s);
        return fin_error(FIN_ERR_MEMORY, "out of memory for %zu vertices", n_vertices);
    }
    return FIN_OK;
}

static void surface_put(fin_gl_surface *s, size_t v, const double *x, const double *n)
{
    for (int k = 0; k < 3; k++) {
        s->xyz[3 * v + (size_t)k] = (float)x[k];
        s->normal[3 * v + (size_t)k] = (float)n[k];
    }
}

/* An indexed surface over all @p n_points points (x, unit normals; texture
 * coordinates when @p textured, filled by the caller) with room for @p n_indices
 * indices; the points must be numbered within 32 bits. */
static int indexed_surface_alloc(fin_gl_surface *s, size_t n_points, const double *x,
                                 const double *normals, size_t n_indices, int textured,
                                 const float rgba[4])
{
    if (n_points > 0xffffffffu)
        return fin_error(FIN_ERR_INPUT, "%zu points: at most 2^32 - 1 can be drawn", n_points);
    FIN_CALL(surface_alloc(s, n_points, textured, rgba));
    s->index = fin_malloc((n_indices ? n_indices : 1) * sizeof *s->index);
    if (!s->index) {
        surface_free(s);
        return fin_error(FIN_ERR_MEMORY, "out of memory for %zu vertex indices", n_indices);
    }
    for (size_t p = 0; p < n_points; p++)
        surface_put(s, p, x + 3 * p, normals + 3 * p);
    s->n_vertices = n_points;
    return FIN_OK;
}

/* A plain (untextured) surface of a whole mesh: the target overlay. */
static int plain_surface(const fin_mesh *mesh, const float rgba[4], fin_gl_surface *s)
{
    int64_t *tri = NULL;
    size_t n_tri = 0;
    double *x = NULL, *nrm = NULL, area[3];
    int status = FIN_OK;
    memset(s, 0, sizeof *s);
    FIN_TRY(fin_mesh_triangulate(mesh, &tri, &n_tri, NULL));
    FIN_TRY(fin_mesh_current_points(mesh, &x));
    FIN_TRY(point_normals(mesh->n_points, x, tri, n_tri, &nrm, area));
    FIN_TRY(indexed_surface_alloc(s, mesh->n_points, x, nrm, 3 * n_tri, 0, rgba));
    for (size_t v = 0; v < 3 * n_tri; v++)
        s->index[v] = (unsigned)tri[v];
    s->n_indices = 3 * n_tri;
cleanup:
    fin_free(tri);
    fin_free(x);
    fin_free(nrm);
    return status;
}

/* --- field ------------------------------------------------------------------------- */

/* Append the names of the arrays of a list to buf. */
static void list_arrays(const fin_array_list *list, const char *kind, char *buf, size_t size)
{
    for (size_t i = 0; i < list->count; i++) {
        size_t used = strlen(buf);
        snprintf(buf + used, size - used, "%s%s (%s)", used ? ", " : "", list->items[i]->name, kind);
    }
}

/* Values of the named field, per point or per cell (scalar or vector magnitude). */
static int field_values(const fin_mesh *mesh, const char *name, double **values, int *is_cell,
                        int *is_vector)
{
    const fin_array *a = fin_mesh_point_array(mesh, name);
    *is_cell = 0;
    if (!a) {
        a = fin_mesh_cell_array(mesh, name);
        *is_cell = 1;
    }
    if (!a) {
        char names[1024] = "";
        list_arrays(&mesh->point_data, "point", names, sizeof names);
        list_arrays(&mesh->cell_data, "cell", names, sizeof names);
        return fin_error(FIN_ERR_USAGE, "field '%s': no point or cell array of that name (the mesh has: %s)",
                         name, names[0] ? names : "no arrays");
    }
    size_t n = a->tuples;
    if (n != (*is_cell ? mesh->n_cells : mesh->n_points) || a->components < 1)
        return fin_error(FIN_ERR_INPUT, "field '%s': %zu tuples of %d for %zu %s", name, n, a->components,
                         *is_cell ? mesh->n_cells : mesh->n_points, *is_cell ? "cells" : "points");
    *is_vector = a->components > 1;
    double *v = fin_malloc((n ? n : 1) * sizeof *v);
    if (!v)
        return fin_error(FIN_ERR_MEMORY, "out of memory for field '%s'", name);
    for (size_t i = 0; i < n; i++) {
        double sum = 0.0;
        for (int c = 0; c < a->components; c++) {
            size_t k = i * (size_t)a->components + (size_t)c;
            double x = a->type == FIN_ARRAY_INT ? (double)a->ints[k] : a->reals[k];
            sum += x * x;
            if (a->components == 1)
                sum = x;
        }
        v[i] = a->components == 1 ? sum : sqrt(sum);
    }
    *values = v;
    return FIN_OK;
}

/* Unit for the colorbar: the option, metadata "units"[name], or a table of known fields. */
static const char *field_unit(const fin_mesh *mesh, const char *name, const char *option)
{
    static const char *const known[][2] = {
        {"displacement", "mm"}, {"bldm", "mm"}, {"BLDM", "mm"}, {"distance", "mm"},
        {"point_distance", "mm"}, {"contact_pressure", "MPa"}, {"pressure", "MPa"},
        {"thickness", "mm"}};
    if (option)
        return option;
    json_t *units = json_object_get(mesh->metadata, "units");
    const char *u = json_string_value(json_object_get(units, name));
    if (u)
        return u;
    for (size_t i = 0; i < sizeof known / sizeof known[0]; i++)
        if (strcmp(name, known[i][0]) == 0)
            return known[i][1];
    return "";
}

/* --- regions -------------------------------------------------------------------------- */

/* in[cell] = 1 for the cells of region @p tag: a cell array (non-zero), a point array (all
 * points non-zero) or a cell set. */
static int region_cells(const fin_mesh *mesh, const char *tag, unsigned char *in)
{
    memset(in, 0, mesh->n_cells);
    const fin_array *a = fin_mesh_cell_array(mesh, tag);
    if (a) {
        for (size_t c = 0; c < mesh->n_cells; c++) {
            size_t k = c * (size_t)a->components;
            in[c] = a->type == FIN_ARRAY_INT ? a->ints[k] != 0 : a->reals[k] != 0.0;
        }
        return FIN_OK;
    }
    a = fin_mesh_point_array(mesh, tag);
    if (a) {
        for (size_t c = 0; c < mesh->n_cells; c++) {
            const int64_t *p = fin_mesh_cell_points(mesh, c);
            int all = 1;
            for (size_t i = 0; i < fin_mesh_cell_size(mesh, c); i++) {
                size_t k = (size_t)p[i] * (size_t)a->components;
                all &= a->type == FIN_ARRAY_INT ? a->ints[k] != 0 : a->reals[k] != 0.0;
            }
            in[c] = (unsigned char)all;
        }
        return FIN_OK;
    }
    const fin_set *set = fin_mesh_cell_set(mesh, tag);
    if (set) {
        for (size_t i = 0; i < set->count; i++)
            if (set->ids[i] >= 0 && (size_t)set->ids[i] < mesh->n_cells)
                in[set->ids[i]] = 1;
        return FIN_OK;
    }
    return fin_error(FIN_ERR_USAGE, "outline '%s': no cell array, point array or cell set of that name",
                     tag);
}

/* --- annulus plane -------------------------------------------------------------------- */

/* Eigenvector of the smallest eigenvalue of a symmetric 3x3 matrix (cyclic Jacobi). */
static void smallest_eigenvector(double a[3][3], double out[3])
{
    double v[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    for (int sweep = 0; sweep < 50; sweep++) {
        double off = fabs(a[0][1]) + fabs(a[0][2]) + fabs(a[1][2]);
        double scale = fabs(a[0][0]) + fabs(a[1][1]) + fabs(a[2][2]);
        if (off <= 1e-15 * scale || off == 0.0)
            break;
        for (int p = 0; p < 2; p++)
            for (int q = p + 1; q < 3; q++) {
                if (a[p][q] == 0.0)
                    continue;
                double theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
                double t = (theta >= 0 ? 1.0 : -1.0) / (fabs(theta) + sqrt(theta * theta + 1.0));
                double c = 1.0 / sqrt(t * t + 1.0), s = t * c;
                for (int k = 0; k < 3; k++) { /* A <- A J */
                    double akp = a[k][p], akq = a[k][q];
                    a[k][p] = c * akp - s * akq;
                    a[k][q] = s * akp + c * akq;
                }
                for (int k = 0; k < 3; k++) { /* A <- J^T A */
                    double apk = a[p][k], aqk = a[q][k];
                    a[p][k] = c * apk - s * aqk;
                    a[q][k] = s * apk + c * aqk;
                }
                for (int k = 0; k < 3; k++) {
                    double vkp = v[k][p], vkq = v[k][q];
                    v[k][p] = c * vkp - s * vkq;
                    v[k][q] = s * vkp + c * vkq;
                }
            }
    }
    int m = 0;
    for (int i = 1; i < 3; i++)
        if (a[i][i] < a[m][m])
            m = i;
    for (int k = 0; k < 3; k++)
        out[k] = v[k][m];
}

/* Annulus normal (unit, to the atrium): best-fit plane of the annulus points ("annulus"
 * point array or node set), else of the boundary points, else of all points. */
static int annulus_normal(const fin_mesh *mesh, const double *x, const double area_vector[3],
                          double normal[3])
{
    int status = FIN_OK;
    unsigned char *use = fin_calloc(mesh->n_points ? mesh->n_points : 1, 1);
    uint64_t *keys = NULL;
    size_t n_keys = 0, count = 0;
    if (!use)
        return fin_error(FIN_ERR_MEMORY, "out of memory for the annulus");
    const fin_array *a = fin_mesh_point_array(mesh, "annulus");
    const fin_set *set = fin_mesh_node_set(mesh, "annulus");
    if (a) {
        for (size_t p = 0; p < mesh->n_points; p++) {
            size_t k = p * (size_t)a->components;
            use[p] = a->type == FIN_ARRAY_INT ? a->ints[k] != 0 : a->reals[k] != 0.0;
        }
    } else if (set) {
        for (size_t i = 0; i < set->count; i++)
            if (set->ids[i] >= 0 && (size_t)set->ids[i] < mesh->n_points)
                use[set->ids[i]] = 1;
    } else {
        FIN_TRY(collect_edges(mesh, NULL, &keys, &n_keys));
        for (size_t i = 0; i < n_keys;) {
            size_t j = i + 1;
            while (j < n_keys && keys[j] == keys[i])
                j++;
            if (j - i == 1)
                use[keys[i] >> 32] = use[keys[i] & 0xffffffffu] = 1;
            i = j;
        }
    }
    for (size_t p = 0; p < mesh->n_points; p++)
        count += use[p];
    if (count < 3)
        memset(use, 1, mesh->n_points);
    double mean[3] = {0, 0, 0}, cov[3][3] = {{0}};
    count = 0;
    for (size_t p = 0; p < mesh->n_points; p++)
        if (use[p]) {
            for (int k = 0; k < 3; k++)
                mean[k] += x[3 * p + (size_t)k];
            count++;
        }
    for (int k = 0; k < 3; k++)
        mean[k] /= (double)count;
    for (size_t p = 0; p < mesh->n_points; p++)
        if (use[p])
            for (int i = 0; i < 3; i++)
                for (int j = 0; j < 3; j++)
                    cov[i][j] += (x[3 * p + (size_t)i] - mean[i]) * (x[3 * p + (size_t)j] - mean[j]);
    smallest_eigenvector(cov, normal);
    normalize3(normal);
    /* orientation: where the annulus is known and the leaflets clearly hang to one side of
     * its plane (more than 5 % of the annulus RMS radius) in the mesh's own, reference
     * points, that side is the ventricle; otherwise the FE normals' side is the atrium.
     * The reference, not the drawn state: closed leaflets billow toward the atrium and
     * may have more of their area above the annulus than below (TC2 closed: bellies at
     * +3.6 mm, free edges at -5 mm), which flipped the side views of a result. */
    int oriented = 0;
    if ((a || set) && count >= 3) {
        /* the reference: the mesh's own points, or the reference_position array of a
         * stage output that stores the deformed points (finesse-bldm) */
        const fin_array *rp = fin_mesh_point_array(mesh, "reference_position");
        const double *X = rp && rp->components == 3 && rp->type == FIN_ARRAY_REAL ? rp->reals : mesh->points;
        double all[3] = {0, 0, 0}, radius2 = 0.0, ref_mean[3] = {0, 0, 0};
        for (size_t p = 0; p < mesh->n_points; p++)
            for (int k = 0; k < 3; k++) {
                all[k] += X[3 * p + (size_t)k] / (double)mesh->n_points;
                if (use[p])
                    ref_mean[k] += X[3 * p + (size_t)k] / (double)count;
            }
        for (size_t p = 0; p < mesh->n_points; p++)
            if (use[p])
                for (int k = 0; k < 3; k++)
                    radius2 += (X[3 * p + (size_t)k] - ref_mean[k]) * (X[3 * p + (size_t)k] - ref_mean[k]) /
                               (double)count;
        double offset[3] = {all[0] - ref_mean[0], all[1] - ref_mean[1], all[2] - ref_mean[2]};
        double d = dot3(offset, normal);
        if (fabs(d) > 0.05 * sqrt(radius2)) {
            if (d > 0.0)
                for (int k = 0; k < 3; k++)
                    normal[k] = -normal[k];
            oriented = 1;
        }
    }
    if (!oriented && dot3(normal, area_vector) < 0.0)
        for (int k = 0; k < 3; k++)
            normal[k] = -normal[k];
cleanup:
    fin_free(use);
    fin_free(keys);
    return status;
}

/* Camera axes of a view from the annulus normal n. */
static void view_axes(enum fin_render_view view, const double n[3], double right[3], double up[3],
                      double toward[3])
{
    double u[3], r[3];
    const double anterior[3] = {0.0, -1.0, 0.0}, superior[3] = {0.0, 0.0, 1.0};
    const double *ref = fabs(dot3(anterior, n)) < 0.95 ? anterior : superior;
    double d = dot3(ref, n);
    for (int k = 0; k < 3; k++)
        u[k] = ref[k] - d * n[k];
    normalize3(u);
    cross3(u, n, r);
    for (int k = 0; k < 3; k++) {
        switch (view) {
        case FIN_VIEW_VENTRICULAR:
            toward[k] = -n[k], up[k] = u[k];
            break;
        case FIN_VIEW_SIDE:
            toward[k] = r[k], up[k] = n[k];
            break;
        case FIN_VIEW_SIDE2:
            toward[k] = u[k], up[k] = n[k];
            break;
        default:
            toward[k] = n[k], up[k] = u[k];
            break;
        }
    }
    cross3(up, toward, right);
}

/* Fit an orthographic camera to the points (mesh, then target) for the panel's viewport;
 * returns the aspect ratio (width/height) of the content with its margins. */
static double fit_camera(fin_render_panel *panel, const double n[3], const double *x, size_t n_x,
                       const double *y, size_t n_y)
{
    fin_gl_camera *c = &panel->camera;
    view_axes(panel->view, n, c->right, c->up, c->toward);
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    const double *axes[3] = {c->right, c->up, c->toward};
    for (int pass = 0; pass < 2; pass++) {
        const double *p = pass ? y : x;
        size_t np = pass ? n_y : n_x;
        for (size_t i = 0; i < np; i++)
            for (int k = 0; k < 3; k++) {
                double d = dot3(p + 3 * i, axes[k]);
                if (d < lo[k])
                    lo[k] = d;
                if (d > hi[k])
                    hi[k] = d;
            }
    }
    double span[3], mid[3];
    for (int k = 0; k < 3; k++) {
        span[k] = hi[k] - lo[k];
        mid[k] = 0.5 * (hi[k] + lo[k]);
    }
    double size = fmax(fmax(span[0], span[1]), span[2]);
    if (!(size > 0.0))
        size = 1.0;
    for (int k = 0; k < 3; k++)
        c->center[k] = mid[0] * c->right[k] + mid[1] * c->up[k] + mid[2] * c->toward[k];
    double margin = 1.08; /* 4 % on each side */
    double hw = 0.5 * fmax(span[0], 1e-3 * size) * margin;
    double hh = 0.5 * fmax(span[1], 1e-3 * size) * margin;
    double content_aspect = hw / hh;
    double aspect = (double)panel->width / (double)panel->height;
    if (hw / hh < aspect)
        hw = hh * aspect;
    else
        hh = hw / aspect;
    c->half_width = hw;
    c->half_height = hh;
    double pad = 0.1 * size + 1e-6;
    c->distance = 0.5 * span[2] + pad + 1.0;
    c->depth_near = c->distance - 0.5 * span[2] - pad;
    c->depth_far = c->distance + 0.5 * span[2] + pad;
    panel->pixels_per_mm = (double)panel->width / (2.0 * hw);
    return content_aspect;
}

void fin_render_project(const fin_render_panel *panel, const double xyz[3], double *px, double *py)
{
    const fin_gl_camera *c = &panel->camera;
    double d[3] = {xyz[0] - c->center[0], xyz[1] - c->center[1], xyz[2] - c->center[2]};
    *px = panel->x + 0.5 * panel->width + panel->pixels_per_mm * dot3(d, c->right);
    *py = panel->y + 0.5 * panel->height - panel->pixels_per_mm * dot3(d, c->up);
}

static double seconds(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* CPU time of the process (all threads), s. */
static double cpu_seconds(void)
{
    struct timespec t;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* Wall and CPU time of the steps of a figure, for -v ("geometry 0.012/0.010 s, ..."). */
typedef struct step_times {
    double wall, cpu;
    char text[512];
} step_times;

static void step_start(step_times *t)
{
    t->wall = seconds();
    t->cpu = cpu_seconds();
    t->text[0] = '\0';
}

static void step_done(step_times *t, const char *name)
{
    double wall = seconds(), cpu = cpu_seconds();
    size_t used = strlen(t->text);
    snprintf(t->text + used, sizeof t->text - used, "%s%s %.3f/%.3f", used ? ", " : "", name,
             wall - t->wall, cpu - t->cpu);
    t->wall = wall;
    t->cpu = cpu;
}

/* --- the figure -------------------------------------------------------------------------- */

static int font_ready(fin_renderer *r)
{
    if (!r->font)
        FIN_CALL(fin_font_open(NULL, &r->font));
    return FIN_OK;
}

static int check_options(const fin_mesh *mesh, const fin_render_options *o)
{
    if (o->width <= 0 || o->height <= 0)
        return fin_error(FIN_ERR_USAGE, "figure size %dx%d: width and height must be positive",
                         o->width, o->height);
    if (o->width > FIN_FIGURE_MAX_SIZE || o->height > FIN_FIGURE_MAX_SIZE)
        return fin_error(FIN_ERR_USAGE, "figure size %dx%d: at most %d pixels a side", o->width,
                         o->height, FIN_FIGURE_MAX_SIZE);
    if (o->width < 64 || o->height < 64)
        return fin_error(FIN_ERR_USAGE, "figure size %dx%d: at least 64 pixels a side", o->width,
                         o->height);
    if (o->supersample < 1 || o->supersample > 4)
        return fin_error(FIN_ERR_USAGE, "supersampling %d: expected 1 to 4", o->supersample);
    if ((unsigned)o->view > FIN_VIEW_ALL)
        return fin_error(FIN_ERR_USAGE, "unknown view %d", (int)o->view);
    if (o->fixed_range && !(isfinite(o->range_min) && isfinite(o->range_max) &&
                            o->range_min < o->range_max))
        return fin_error(FIN_ERR_USAGE, "range %g:%g: expected finite MIN < MAX", o->range_min,
                         o->range_max);
    if (!mesh || mesh->n_points == 0 || mesh->n_cells == 0)
        return fin_error(FIN_ERR_INPUT, "the mesh has no %s: nothing to draw",
                         mesh && mesh->n_points ? "cells" : "points");
    if (o->deformed == 1) {
        const fin_array *u = fin_mesh_point_array(mesh, "displacement");
        if (!u || u->components != 3 || u->type != FIN_ARRAY_REAL)
            return fin_error(FIN_ERR_USAGE,
                             "--deformed: the mesh has no 3-component point array \"displacement\"");
    }
    return FIN_OK;
}

int fin_render_check(const fin_mesh *mesh, const fin_render_options *o)
{
    FIN_CALL(check_options(mesh, o));
    if (o->field) {
        const fin_array *a = fin_mesh_point_array(mesh, o->field);
        int is_cell = !a;
        if (!a)
            a = fin_mesh_cell_array(mesh, o->field);
        if (!a) {
            char names[1024] = "";
            list_arrays(&mesh->point_data, "point", names, sizeof names);
            list_arrays(&mesh->cell_data, "cell", names, sizeof names);
            return fin_error(FIN_ERR_USAGE,
                             "field '%s': no point or cell array of that name (the mesh has: %s)",
                             o->field, names[0] ? names : "no arrays");
        }
        if (a->tuples != (is_cell ? mesh->n_cells : mesh->n_points) || a->components < 1)
            return fin_error(FIN_ERR_INPUT, "field '%s': %zu tuples of %d for %zu %s", o->field,
                             a->tuples, a->components, is_cell ? mesh->n_cells : mesh->n_points,
                             is_cell ? "cells" : "points");
    }
    for (size_t i = 0; i < o->n_outlines; i++)
        if (!fin_mesh_cell_array(mesh, o->outlines[i]) && !fin_mesh_point_array(mesh, o->outlines[i]) &&
            !fin_mesh_cell_set(mesh, o->outlines[i]))
            return fin_error(FIN_ERR_USAGE,
                             "outline '%s': no cell array, point array or cell set of that name",
                             o->outlines[i]);
    if (o->target && (o->target->n_points == 0 || o->target->n_cells == 0))
        return fin_error(FIN_ERR_INPUT, "the target surface has no cells");
    return FIN_OK;
}

/* Layout in final pixels. */
typedef struct layout {
    int unit;                      /* base length, pixels */
    int title_px, tick_px, label_px, panel_px;
    int plot_x, plot_y, plot_w, plot_h;
    int bar_x, bar_y, bar_w, bar_h, tick_len, tick_gap, label_x;
    int legend_y, legend_h;
} layout;

int fin_render_figure(fin_renderer *renderer, const fin_mesh *mesh,
                      const fin_render_options *o, fin_image **out, fin_render_info *info_out)
{
    int status = FIN_OK;
    int64_t *tri = NULL, *parent = NULL;
    size_t n_tri = 0;
    double *x = NULL, *normals = NULL, *values = NULL, *target_x = NULL;
    fin_gl_surface surface = {0}, nan_surface = {0}, overlay = {0};
    fin_gl_lines edges = {0}, *outlines = NULL;
    uint64_t *keys = NULL;
    unsigned char *in = NULL, *region_empty = NULL;
    fin_image *image = NULL;
    fin_render_info info;
    char **tick_text = NULL;
    memset(&info, 0, sizeof info);
    *out = NULL;

    FIN_TRY(check_options(mesh, o));
    int ss = o->supersample;
    step_times times;
    step_start(&times);

    /* 1. positions, triangles, normals */
    const fin_array *u = fin_mesh_point_array(mesh, "displacement");
    int deformed = o->deformed == 1 ||
                   (o->deformed < 0 && u && u->components == 3 && u->type == FIN_ARRAY_REAL);
    info.deformed = deformed;
    if (deformed) {
        FIN_TRY(fin_mesh_current_points(mesh, &x));
    } else {
        x = fin_malloc(3 * mesh->n_points * sizeof *x);
        if (!x) {
            status = fin_error(FIN_ERR_MEMORY, "out of memory for %zu points", mesh->n_points);
            goto cleanup;
        }
        memcpy(x, mesh->points, 3 * mesh->n_points * sizeof *x);
    }
    for (size_t i = 0; i < 3 * mesh->n_points; i++)
        if (!isfinite(x[i])) {
            status = fin_error(FIN_ERR_INPUT, "point %zu has a non-finite %s coordinate", i / 3,
                               deformed ? "deformed" : "reference");
            goto cleanup;
        }
    FIN_TRY(fin_mesh_triangulate(mesh, &tri, &n_tri, &parent));
    if (n_tri == 0) {
        status = fin_error(FIN_ERR_INPUT, "the mesh has no triangles or quads: nothing to draw");
        goto cleanup;
    }
    info.n_triangles = n_tri;
    double area_vector[3];
    FIN_TRY(point_normals(mesh->n_points, x, tri, n_tri, &normals, area_vector));

    step_done(&times, "geometry");

    /* 2. field */
    int is_cell = 0, is_vector = 0;
    char label[512] = "";
    if (o->field) {
        FIN_TRY(field_values(mesh, o->field, &values, &is_cell, &is_vector));
        info.field_is_cell = is_cell;
        size_t n_values = is_cell ? mesh->n_cells : mesh->n_points;
        double lo = INFINITY, hi = -INFINITY;
        for (size_t i = 0; i < n_values; i++)
            if (isfinite(values[i])) {
                lo = fmin(lo, values[i]);
                hi = fmax(hi, values[i]);
            } else {
                info.n_nan++;
            }
        if (o->fixed_range) {
            lo = o->range_min;
            hi = o->range_max;
        } else if (!(lo <= hi)) {
            fin_warning("field '%s' has no finite value: drawn grey", o->field);
            lo = 0.0, hi = 1.0;
        } else if (lo == hi) {
            double d = lo != 0.0 ? 0.05 * fabs(lo) : 0.5;
            lo -= d, hi += d;
        }
        info.range_min = lo;
        info.range_max = hi;
        const char *unit = field_unit(mesh, o->field, o->unit);
        snprintf(label, sizeof label, "%s%s%s%s%s", o->field, is_vector ? " magnitude" : "",
                 unit[0] ? " (" : "", unit, unit[0] ? ")" : "");
        /* per-corner values; triangles with a non-finite corner go to the grey surface */
        size_t n_good = 0, n_bad = 0;
        for (size_t t = 0; t < n_tri; t++) {
            int good = 1;
            for (int v = 0; v < 3; v++)
                good &= isfinite(values[is_cell ? (size_t)parent[t] : (size_t)tri[3 * t + (size_t)v]]);
            good ? n_good++ : n_bad++;
        }
        size_t g = 0, b = 0;
        double scale = 1.0 / (hi - lo);
        if (is_cell) {
            /* one value per cell: 3 vertices per triangle, each with its cell's value */
            FIN_TRY(surface_alloc(&surface, 3 * n_good, 1, plain_rgba));
        } else {
            /* point values: the points are the vertices, shared by their triangles */
            FIN_TRY(indexed_surface_alloc(&surface, mesh->n_points, x, normals, 3 * n_good, 1,
                                          plain_rgba));
            for (size_t p = 0; p < mesh->n_points; p++) {
                double v = isfinite(values[p]) ? (values[p] - lo) * scale : 0.0;
                v = v < 0.0 ? 0.0 : v > 1.0 ? 1.0 : v;
                surface.texcoord[p] = (float)((0.5 + v * (FIN_COLORMAP_SIZE - 1)) / FIN_COLORMAP_SIZE);
            }
        }
        FIN_TRY(surface_alloc(&nan_surface, 3 * n_bad, 0, nan_rgba));
        for (size_t t = 0; t < n_tri; t++) {
            double val[3];
            int good = 1;
            for (int v = 0; v < 3; v++) {
                val[v] = values[is_cell ? (size_t)parent[t] : (size_t)tri[3 * t + (size_t)v]];
                good &= isfinite(val[v]);
            }
            for (int v = 0; v < 3; v++) {
                int64_t p = tri[3 * t + (size_t)v];
                if (good && !is_cell) {
                    surface.index[g++] = (unsigned)p;
                } else if (good) {
                    double sv = (val[v] - lo) * scale;
                    sv = sv < 0.0 ? 0.0 : sv > 1.0 ? 1.0 : sv;
                    surface.texcoord[g] = (float)((0.5 + sv * (FIN_COLORMAP_SIZE - 1)) / FIN_COLORMAP_SIZE);
                    surface_put(&surface, g++, x + 3 * p, normals + 3 * p);
                } else {
                    surface_put(&nan_surface, b++, x + 3 * p, normals + 3 * p);
                }
            }
        }
        if (is_cell)
            surface.n_vertices = g;
        else
            surface.n_indices = g;
        nan_surface.n_vertices = b;
    } else {
        FIN_TRY(indexed_surface_alloc(&surface, mesh->n_points, x, normals, 3 * n_tri, 0, plain_rgba));
        for (size_t v = 0; v < 3 * n_tri; v++)
            surface.index[v] = (unsigned)tri[v];
        surface.n_indices = 3 * n_tri;
    }

    step_done(&times, "field");

    /* 3. what the figure asks for */
    if (o->edges) {
        size_t n_keys;
        FIN_TRY(collect_edges(mesh, NULL, &keys, &n_keys));
        FIN_TRY(edges_to_lines(keys, n_keys, 0, x, &edges));
        memcpy(edges.rgb, edge_rgb, sizeof edges.rgb);
        edges.alpha = 0.55f; /* darkens what is under it: readable on dark and light colours */
        edges.width = 1.0f;
        fin_free(keys);
        keys = NULL;
    }
    if (o->n_outlines) {
        outlines = fin_calloc(o->n_outlines, sizeof *outlines);
        region_empty = fin_calloc(o->n_outlines, 1);
        in = fin_malloc(mesh->n_cells);
        if (!outlines || !region_empty || !in) {
            status = fin_error(FIN_ERR_MEMORY, "out of memory for outlines");
            goto cleanup;
        }
        for (size_t i = 0; i < o->n_outlines; i++) {
            size_t n_keys;
            FIN_TRY(region_cells(mesh, o->outlines[i], in));
            FIN_TRY(collect_edges(mesh, in, &keys, &n_keys));
            FIN_TRY(edges_to_lines(keys, n_keys, 1, x, &outlines[i]));
            for (int k = 0; k < 3; k++)
                outlines[i].rgb[k] = outline_palette[i % 4][k] / 255.0f;
            outlines[i].width = 3.0f;
            fin_free(keys);
            keys = NULL;
            region_empty[i] = n_keys == 0;
            if (region_empty[i])
                fin_warning("outline '%s': the region is empty", o->outlines[i]);
            else if (outlines[i].n_segments == 0)
                fin_warning("outline '%s': the region has no boundary (closed)", o->outlines[i]);
        }
    }
    if (o->target) {
        if (o->target->n_points == 0 || o->target->n_cells == 0) {
            status = fin_error(FIN_ERR_INPUT, "the target surface has no cells");
            goto cleanup;
        }
        FIN_TRY(plain_surface(o->target, overlay_rgba, &overlay));
        FIN_TRY(fin_mesh_current_points(o->target, &target_x));
    }

    step_done(&times, "extras");

    /* 4. annulus plane */
    FIN_TRY(annulus_normal(mesh, x, area_vector, info.annulus_normal));
    step_done(&times, "annulus");

    /* 5. layout */
    layout L;
    memset(&L, 0, sizeof L);
    int W = o->width, H = o->height;
    L.unit = (int)lround(fmin(W, H * 4.0 / 3.0) / 100.0);
    if (L.unit < 4)
        L.unit = 4;
    L.title_px = (int)lround(2.4 * L.unit);
    L.label_px = (int)lround(1.9 * L.unit);
    L.tick_px = (int)lround(1.7 * L.unit);
    L.panel_px = (int)lround(1.9 * L.unit);
    int margin = (int)lround(1.5 * L.unit);
    int top = margin, bottom = margin, right = margin;
    int need_text = o->title || (o->field && o->colorbar) || o->view == FIN_VIEW_ALL || o->n_outlines;
    if (need_text)
        FIN_TRY(font_ready(renderer));
    fin_text_extent ext;
    if (o->title) {
        FIN_TRY(fin_text_measure(renderer->font, L.title_px, o->title, &ext));
        while (ext.width > W - 2 * margin && L.title_px > 8) {
            L.title_px--;
            FIN_TRY(fin_text_measure(renderer->font, L.title_px, o->title, &ext));
        }
        top = margin + ext.ascent + ext.descent + margin / 2;
    }
    size_t n_ticks = 0;
    int decimals = 0, scientific = 0, tick_w = 0;
    int has_colorbar = o->field && o->colorbar;
    if (has_colorbar) {
        n_ticks = fin_render_ticks(info.range_min, info.range_max, info.ticks, 32, &decimals);
        info.n_ticks = n_ticks;
        double big = fmax(fabs(info.range_min), fabs(info.range_max));
        scientific = big >= 1e5 || decimals > 4;
        tick_text = fin_calloc(n_ticks ? n_ticks : 1, sizeof *tick_text);
        if (!tick_text) {
            status = fin_error(FIN_ERR_MEMORY, "out of memory for tick labels");
            goto cleanup;
        }
        for (size_t i = 0; i < n_ticks; i++) {
            char buf[80];
            format_tick(info.ticks[i], decimals, scientific, buf, sizeof buf);
            tick_text[i] = fin_strdup(buf);
            if (!tick_text[i]) {
                status = fin_error(FIN_ERR_MEMORY, "out of memory for tick labels");
                goto cleanup;
            }
            FIN_TRY(fin_text_measure(renderer->font, L.tick_px, buf, &ext));
            if (ext.width > tick_w)
                tick_w = ext.width;
        }
        FIN_TRY(fin_text_measure(renderer->font, L.label_px, label, &ext));
        L.bar_w = (int)lround(2.2 * L.unit);
        L.tick_len = (int)lround(0.7 * L.unit);
        L.tick_gap = (int)lround(0.5 * L.unit);
        right = margin + L.bar_w + L.tick_len + L.tick_gap + tick_w + 2 * L.tick_gap +
                ext.ascent + ext.descent + margin;
    }
    if (o->n_outlines) {
        FIN_TRY(fin_text_measure(renderer->font, L.label_px, "Ag", &ext));
        L.legend_h = ext.ascent + ext.descent;
        bottom = margin + L.legend_h + margin / 2;
    }
    L.plot_x = margin;
    L.plot_y = top;
    L.plot_w = W - margin - right;
    L.plot_h = H - top - bottom;
    if (L.plot_w < 16 || L.plot_h < 16) {
        status = fin_error(FIN_ERR_USAGE, "figure size %dx%d is too small for its title, colorbar and labels",
                           W, H);
        goto cleanup;
    }
    L.legend_y = H - margin - L.legend_h;

    /* panels */
    int panel_label_h = 0;
    if (o->view == FIN_VIEW_ALL) {
        FIN_TRY(fin_text_measure(renderer->font, L.panel_px, "Ag", &ext));
        panel_label_h = ext.ascent + ext.descent + L.unit / 2;
        info.n_panels = 4;
        for (int i = 0; i < 4; i++) {
            fin_render_panel *p = &info.panels[i];
            int col = i % 2, row = i / 2;
            int x0 = L.plot_x + col * L.plot_w / 2, x1 = L.plot_x + (col + 1) * L.plot_w / 2;
            int y0 = L.plot_y + row * L.plot_h / 2, y1 = L.plot_y + (row + 1) * L.plot_h / 2;
            p->view = (enum fin_render_view)i;
            p->x = x0;
            p->y = y0 + panel_label_h;
            p->width = x1 - x0;
            p->height = y1 - y0 - panel_label_h;
        }
    } else {
        info.n_panels = 1;
        fin_render_panel *p = &info.panels[0];
        p->view = o->view;
        p->x = L.plot_x;
        p->y = L.plot_y;
        p->width = L.plot_w;
        p->height = L.plot_h;
        /* a single view narrower than the space: shrink the 3D area to it and centre it
         * with the colorbar, so that the colorbar sits beside the surface */
        double aspect = fit_camera(p, info.annulus_normal, x, mesh->n_points, target_x,
                                   o->target ? o->target->n_points : 0);
        int narrow = (int)ceil(L.plot_h * aspect);
        if (narrow < 16)
            narrow = 16;
        if (narrow < L.plot_w) {
            L.plot_x += (L.plot_w - narrow) / 2;
            L.plot_w = narrow;
            p->x = L.plot_x;
            p->width = L.plot_w;
        }
    }
    for (size_t i = 0; i < info.n_panels; i++)
        fit_camera(&info.panels[i], info.annulus_normal, x, mesh->n_points, target_x,
                   o->target ? o->target->n_points : 0);
    if (has_colorbar) {
        L.bar_h = (int)lround(0.72 * L.plot_h);
        L.bar_x = L.plot_x + L.plot_w + margin;
        L.bar_y = L.plot_y + (L.plot_h - L.bar_h) / 2;
        L.label_x = L.bar_x + L.bar_w + L.tick_len + L.tick_gap + tick_w + 2 * L.tick_gap;
        info.has_colorbar = 1;
        info.colorbar_x = L.bar_x;
        info.colorbar_y = L.bar_y;
        info.colorbar_width = L.bar_w;
        info.colorbar_height = L.bar_h;
    }

    step_done(&times, "layout");

    /* 6. GL */
    int gw = L.plot_w * ss, gh = L.plot_h * ss;
    if (!renderer->context)
        FIN_TRY(fin_gl_context_create(gw, gh, &renderer->context));
    else
        FIN_TRY(fin_gl_context_resize(renderer->context, gw, gh));
    step_done(&times, "context");
    fin_gl_scene_clear(gw, gh, background_rgb);
    fin_gl_scene scene = {0};
    scene.surface = &surface;
    scene.nan_surface = nan_surface.n_vertices ? &nan_surface : NULL;
    scene.colormap = fin_colormap_table(o->colormap);
    scene.edges = o->edges ? &edges : NULL;
    scene.outlines = outlines;
    scene.n_outlines = outlines ? o->n_outlines : 0;
    scene.overlay = o->target ? &overlay : NULL;
    for (size_t i = 0; i < info.n_panels; i++) {
        const fin_render_panel *p = &info.panels[i];
        int gx = (p->x - L.plot_x) * ss;
        int gy = (L.plot_h - (p->y - L.plot_y) - p->height) * ss;
        FIN_TRY(fin_gl_scene_draw(&scene, &p->camera, gx, gy, p->width * ss, p->height * ss, ss));
    }
    step_done(&times, "draw calls");
    const unsigned char *rgba = fin_gl_context_pixels(renderer->context);
    step_done(&times, "finish");
    FIN_TRY(fin_image_create(W, H, NULL, &image));
    fin_image_downsample_rgba(image, L.plot_x, L.plot_y, L.plot_w, L.plot_h, rgba, gw, ss);
    step_done(&times, "downsample");

    /* 7. 2D parts, at the final size */
    if (o->title) {
        FIN_TRY(fin_text_measure(renderer->font, L.title_px, o->title, &ext));
        FIN_TRY(fin_text_draw(image, renderer->font, L.title_px, o->title, (W - ext.width) / 2,
                              margin, text_rgb, FIN_TEXT_HORIZONTAL));
    }
    if (o->view == FIN_VIEW_ALL)
        for (size_t i = 0; i < 4; i++) {
            const fin_render_panel *p = &info.panels[i];
            FIN_TRY(fin_text_draw(image, renderer->font, L.panel_px, view_labels[p->view],
                                  p->x + L.unit, p->y - panel_label_h, text_rgb, FIN_TEXT_HORIZONTAL));
        }
    if (has_colorbar) {
        for (int j = 0; j < L.bar_h; j++) {
            unsigned char rgb[3];
            fin_colormap_lookup(o->colormap, (double)(L.bar_h - 1 - j) / (double)(L.bar_h - 1), rgb);
            fin_image_fill_rect(image, L.bar_x, L.bar_y + j, L.bar_w, 1, rgb);
        }
        int line = L.unit / 8 > 1 ? L.unit / 8 : 1;
        const unsigned char frame[3] = {60, 60, 60};
        fin_image_fill_rect(image, L.bar_x - line, L.bar_y - line, L.bar_w + 2 * line, line, frame);
        fin_image_fill_rect(image, L.bar_x - line, L.bar_y + L.bar_h, L.bar_w + 2 * line, line, frame);
        fin_image_fill_rect(image, L.bar_x - line, L.bar_y, line, L.bar_h, frame);
        fin_image_fill_rect(image, L.bar_x + L.bar_w, L.bar_y, line, L.bar_h, frame);
        double span = info.range_max - info.range_min;
        for (size_t i = 0; i < n_ticks; i++) {
            double f = (info.ticks[i] - info.range_min) / span;
            int ty = L.bar_y + (L.bar_h - 1) - (int)lround(f * (L.bar_h - 1));
            fin_image_fill_rect(image, L.bar_x + L.bar_w, ty - line / 2, L.tick_len, line, text_rgb);
            FIN_TRY(fin_text_measure(renderer->font, L.tick_px, tick_text[i], &ext));
            int baseline = ty + (int)lround(0.365 * L.tick_px);
            FIN_TRY(fin_text_draw(image, renderer->font, L.tick_px, tick_text[i],
                                  L.bar_x + L.bar_w + L.tick_len + L.tick_gap, baseline - ext.ascent,
                                  text_rgb, FIN_TEXT_HORIZONTAL));
        }
        int label_px = L.label_px;
        FIN_TRY(fin_text_measure(renderer->font, label_px, label, &ext));
        while (ext.width > L.plot_h && label_px > 8) {
            label_px--;
            FIN_TRY(fin_text_measure(renderer->font, label_px, label, &ext));
        }
        FIN_TRY(fin_text_draw(image, renderer->font, label_px, label, L.label_x,
                              L.bar_y + L.bar_h / 2 - ext.width / 2, text_rgb, FIN_TEXT_UP));
    }
    if (o->n_outlines) {
        /* legend: a line swatch and the tag name per outline, centred in the bottom band;
         * a region without cells says so (its outline is not in the picture) */
        int swatch = 3 * L.unit, gap = L.unit, total = 0;
        char name[320];
        for (size_t i = 0; i < o->n_outlines; i++) {
            snprintf(name, sizeof name, "%s%s", o->outlines[i], region_empty[i] ? " (empty)" : "");
            FIN_TRY(fin_text_measure(renderer->font, L.label_px, name, &ext));
            total += swatch + gap + ext.width + (i + 1 < o->n_outlines ? 3 * gap : 0);
        }
        int lx = L.plot_x + (L.plot_w - total) / 2;
        for (size_t i = 0; i < o->n_outlines; i++) {
            snprintf(name, sizeof name, "%s%s", o->outlines[i], region_empty[i] ? " (empty)" : "");
            FIN_TRY(fin_text_measure(renderer->font, L.label_px, name, &ext));
            int thick = (int)lround(outlines[i].width);
            int cy = L.legend_y + ext.ascent - (int)lround(0.365 * L.label_px);
            fin_image_fill_rect(image, lx, cy - thick / 2, swatch, thick, outline_palette[i % 4]);
            FIN_TRY(fin_text_draw(image, renderer->font, L.label_px, name, lx + swatch + gap,
                                  L.legend_y, text_rgb, FIN_TEXT_HORIZONTAL));
            lx += swatch + gap + ext.width + 3 * gap;
        }
    }
    step_done(&times, "2D");
    fin_verbose("figure %dx%d (GL %dx%d), wall/CPU s: %s", W, H, gw, gh, times.text);
    *out = image;
    image = NULL;
    if (info_out)
        *info_out = info;
cleanup:
    fin_free(tri);
    fin_free(parent);
    fin_free(x);
    fin_free(normals);
    fin_free(values);
    fin_free(target_x);
    fin_free(keys);
    fin_free(in);
    surface_free(&surface);
    surface_free(&nan_surface);
    surface_free(&overlay);
    fin_free(edges.xyz);
    if (outlines)
        for (size_t i = 0; i < o->n_outlines; i++)
            fin_free(outlines[i].xyz);
    fin_free(outlines);
    fin_free(region_empty);
    if (tick_text)
        for (size_t i = 0; i < info.n_ticks; i++)
            fin_free(tick_text[i]);
    fin_free(tick_text);
    fin_image_destroy(&image);
    return status;
}
