/* quality.c: element quality and edge adjacency of shell meshes (see quality.h).
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#include "quality.h"

#include "log.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static void sub3(const double *a, const double *b, double *out)
{
    out[0] = a[0] - b[0];
    out[1] = a[1] - b[1];
    out[2] = a[2] - b[2];
}
static void cross3(const double *a, const double *b, double *out)
{
    out[0] = a[1] * b[2] - a[2] * b[1];
    out[1] = a[2] * b[0] - a[0] * b[2];
    out[2] = a[0] * b[1] - a[1] * b[0];
}
static double dot3(const double *a, const double *b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
static double norm3(const double *a) { return sqrt(dot3(a, a)); }

void fin_cell_normal(const fin_mesh *mesh, size_t cell, double normal[3])
{
    const int64_t *ids = fin_mesh_cell_points(mesh, cell);
    size_t n = fin_mesh_cell_size(mesh, cell);
    const double *p0 = mesh->points + 3 * ids[0], *p1 = mesh->points + 3 * ids[1],
                 *p2 = mesh->points + 3 * ids[2];
    double a[3], b[3];
    if (n == 4) {
        const double *p3 = mesh->points + 3 * ids[3];
        sub3(p2, p0, a);
        sub3(p3, p1, b);
    } else {
        sub3(p1, p0, a);
        sub3(p2, p0, b);
    }
    cross3(a, b, normal);
    for (int k = 0; k < 3; k++)
        normal[k] *= 0.5;
}

void fin_cell_centroid(const fin_mesh *mesh, size_t cell, double centroid[3])
{
    const int64_t *ids = fin_mesh_cell_points(mesh, cell);
    size_t n = fin_mesh_cell_size(mesh, cell);
    centroid[0] = centroid[1] = centroid[2] = 0;
    for (size_t i = 0; i < n; i++)
        for (int k = 0; k < 3; k++)
            centroid[k] += mesh->points[3 * ids[i] + k] / (double)n;
}

static int edge_compare(const void *x, const void *y)
{
    const fin_edge *a = x, *b = y;
    if (a->a != b->a)
        return a->a < b->a ? -1 : 1;
    if (a->b != b->b)
        return a->b < b->b ? -1 : 1;
    return 0;
}

int fin_mesh_edges(const fin_mesh *mesh, fin_edge **edges, size_t *n_edges, size_t *nonmanifold)
{
    *edges = NULL;
    *n_edges = 0;
    if (nonmanifold)
        *nonmanifold = 0;
    size_t total = (size_t)mesh->offsets[mesh->n_cells];
    fin_edge *list = fin_malloc((total ? total : 1) * sizeof *list);
    if (!list)
        return fin_error(FIN_ERR_MEMORY, "out of memory for %zu edges", total);
    size_t k = 0;
    for (size_t c = 0; c < mesh->n_cells; c++) {
        const int64_t *ids = fin_mesh_cell_points(mesh, c);
        size_t n = fin_mesh_cell_size(mesh, c);
        for (size_t i = 0; i < n; i++) {
            int64_t a = ids[i], b = ids[(i + 1) % n];
            fin_edge *e = &list[k++];
            e->a = a < b ? a : b;
            e->b = a < b ? b : a;
            e->cell[0] = (int64_t)c;
            e->cell[1] = -1;
            e->forward[0] = a < b;
            e->forward[1] = 0;
        }
    }
    qsort(list, k, sizeof *list, edge_compare);
    size_t out = 0;
    for (size_t i = 0; i < k;) {
        size_t j = i + 1;
        fin_edge e = list[i];
        if (j < k && list[j].a == e.a && list[j].b == e.b) {
            e.cell[1] = list[j].cell[0];
            e.forward[1] = list[j].forward[0];
            j++;
            while (j < k && list[j].a == e.a && list[j].b == e.b) {
                if (nonmanifold)
                    (*nonmanifold)++;
                j++;
            }
        }
        list[out++] = e;
        i = j;
    }
    *edges = list;
    *n_edges = out;
    return FIN_OK;
}

int fin_mesh_quality_compute(const fin_mesh *mesh, fin_mesh_quality *q)
{
    memset(q, 0, sizeof *q);
    q->n_cells = mesh->n_cells;
    q->n_points = mesh->n_points;
    q->min_edge = HUGE_VAL;
    q->max_edge = 0;
    q->min_scaled_jacobian = HUGE_VAL;
    double aspect_sum = 0;
    for (size_t c = 0; c < mesh->n_cells; c++) {
        const int64_t *ids = fin_mesh_cell_points(mesh, c);
        size_t n = fin_mesh_cell_size(mesh, c);
        if (n == 4)
            q->n_quads++;
        else
            q->n_triangles++;
        double normal[3];
        fin_cell_normal(mesh, c, normal);
        double area = norm3(normal);
        q->area += area; /* planar quad: |d1 x d2| / 2 is its area */
        double unit[3] = {0, 0, 0};
        if (area > 0)
            for (int k = 0; k < 3; k++)
                unit[k] = normal[k] / area;
        double lmin = HUGE_VAL, lmax = 0, jmin = HUGE_VAL;
        for (size_t i = 0; i < n; i++) {
            const double *p = mesh->points + 3 * ids[i];
            const double *next = mesh->points + 3 * ids[(i + 1) % n];
            const double *prev = mesh->points + 3 * ids[(i + n - 1) % n];
            double e1[3], e2[3], x[3];
            sub3(next, p, e1);
            sub3(prev, p, e2);
            double l1 = norm3(e1), l2 = norm3(e2);
            if (l1 < lmin)
                lmin = l1;
            if (l1 > lmax)
                lmax = l1;
            cross3(e1, e2, x);
            double j = (l1 > 0 && l2 > 0) ? dot3(x, unit) / (l1 * l2) : 0;
            if (n == 3)
                j *= 2.0 / sqrt(3.0);
            if (j < jmin)
                jmin = j;
        }
        if (lmin < q->min_edge)
            q->min_edge = lmin;
        if (lmax > q->max_edge)
            q->max_edge = lmax;
        double aspect = lmin > 0 ? lmax / lmin : HUGE_VAL;
        aspect_sum += aspect;
        if (aspect > q->max_aspect)
            q->max_aspect = aspect;
        if (jmin < q->min_scaled_jacobian) {
            q->min_scaled_jacobian = jmin;
            q->worst_cell = c;
        }
        if (jmin <= 0)
            q->n_inverted++;
        if (!(lmin > 1e-9 * lmax))
            q->n_degenerate++;
        if (n == 4) {
            const double *p0 = mesh->points + 3 * ids[0], *p1 = mesh->points + 3 * ids[1],
                         *p2 = mesh->points + 3 * ids[2], *p3 = mesh->points + 3 * ids[3];
            double x1[3], x2[3];
            for (int k = 0; k < 3; k++) {
                x1[k] = (p1[k] - p0[k]) + (p2[k] - p3[k]);
                x2[k] = (p2[k] - p1[k]) + (p3[k] - p0[k]);
            }
            double n1 = norm3(x1), n2 = norm3(x2);
            double skew = (n1 > 0 && n2 > 0) ? fabs(dot3(x1, x2)) / (n1 * n2) : 1;
            if (skew > q->max_skew)
                q->max_skew = skew;
        }
    }
    if (mesh->n_cells == 0) {
        q->min_edge = 0;
        q->min_scaled_jacobian = 0;
    }
    q->mean_aspect = mesh->n_cells ? aspect_sum / (double)mesh->n_cells : 0;
    fin_edge *edges = NULL;
    size_t n_edges = 0;
    FIN_CALL(fin_mesh_edges(mesh, &edges, &n_edges, &q->n_nonmanifold));
    for (size_t i = 0; i < n_edges; i++)
        if (edges[i].cell[1] >= 0 && edges[i].forward[0] == edges[i].forward[1])
            q->n_inconsistent++;
    fin_free(edges);
    return FIN_OK;
}

json_t *fin_mesh_quality_to_json(const fin_mesh_quality *q)
{
    return json_pack("{s:I, s:I, s:I, s:I, s:f, s:f, s:f, s:f, s:f, s:f, s:I, s:I, s:I, s:f}",
                     "cells", (json_int_t)q->n_cells, "quads", (json_int_t)q->n_quads, "triangles",
                     (json_int_t)q->n_triangles, "points", (json_int_t)q->n_points, "min_edge_mm",
                     q->min_edge, "max_edge_mm", q->max_edge, "max_aspect_ratio", q->max_aspect,
                     "mean_aspect_ratio", q->mean_aspect, "min_scaled_jacobian",
                     q->min_scaled_jacobian, "max_skew", q->max_skew, "inverted",
                     (json_int_t)q->n_inverted, "degenerate", (json_int_t)q->n_degenerate,
                     "inconsistent_edges", (json_int_t)q->n_inconsistent, "area_mm2", q->area);
}

void fin_mesh_quality_print(const fin_mesh_quality *q)
{
    fin_info("mesh: %zu points, %zu cells (%zu quads, %zu triangles), area %.3f mm^2", q->n_points,
             q->n_cells, q->n_quads, q->n_triangles, q->area);
    fin_info("quality: edge %.4f .. %.4f mm, aspect ratio max %.3f (mean %.3f), "
             "min scaled Jacobian %.4f (cell %zu), max skew %.4f, inverted %zu, degenerate %zu",
             q->min_edge, q->max_edge, q->max_aspect, q->mean_aspect, q->min_scaled_jacobian,
             q->worst_cell, q->max_skew, q->n_inverted, q->n_degenerate);
}

int fin_mesh_quality_check(const fin_mesh_quality *q, double min_scaled_jacobian, const char *where)
{
    if (q->n_cells == 0)
        return fin_error(FIN_ERR_NUMERIC, "%s: the mesh has no cells", where);
    if (q->n_degenerate)
        return fin_error(FIN_ERR_NUMERIC, "%s: %zu degenerate cells (an edge of zero length)", where,
                         q->n_degenerate);
    if (q->n_inverted)
        return fin_error(FIN_ERR_NUMERIC,
                         "%s: %zu inverted cells (cell %zu: scaled Jacobian %.3g); refusing to write",
                         where, q->n_inverted, q->worst_cell, q->min_scaled_jacobian);
    if (q->min_scaled_jacobian < min_scaled_jacobian)
        return fin_error(FIN_ERR_NUMERIC,
                         "%s: cell %zu has scaled Jacobian %.3g < %.3g (badly shaped); refusing to write",
                         where, q->worst_cell, q->min_scaled_jacobian, min_scaled_jacobian);
    if (q->n_inconsistent)
        return fin_error(FIN_ERR_NUMERIC, "%s: %zu edges with inconsistently oriented cells", where,
                         q->n_inconsistent);
    return FIN_OK;
}
