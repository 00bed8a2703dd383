/* surface_boundary.c: boundary loops of a surface and the free edge they show
 * (see surface_boundary.h).
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#include "surface_boundary.h"

#include "geom.h"
#include "log.h"
#include "quality.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

void fin_boundary_loops_clear(fin_boundary_loops *loops)
{
    fin_free(loops->start);
    fin_free(loops->vertices);
    memset(loops, 0, sizeof *loops);
}

int fin_surface_boundary_loops(const fin_mesh *surface, const char *where, fin_boundary_loops *loops)
{
    memset(loops, 0, sizeof *loops);
    fin_edge *edges = NULL;
    size_t n_edges = 0, n = surface->n_points;
    int status = fin_mesh_edges(surface, &edges, &n_edges, NULL);
    if (status != FIN_OK)
        return status;
    /* the two boundary neighbours of every vertex (-1: none yet) */
    int64_t *next = fin_malloc(2 * (n ? n : 1) * sizeof *next);
    unsigned char *seen = fin_calloc(n ? n : 1, 1);
    loops->start = fin_malloc((n + 2) * sizeof *loops->start);
    loops->vertices = fin_malloc((n ? n : 1) * sizeof *loops->vertices);
    if (!next || !seen || !loops->start || !loops->vertices) {
        status = fin_error(FIN_ERR_MEMORY, "out of memory (boundary loops)");
        goto cleanup;
    }
    for (size_t i = 0; i < 2 * n; i++)
        next[i] = -1;
    for (size_t e = 0; e < n_edges; e++) {
        if (edges[e].cell[1] >= 0)
            continue;
        int64_t ends[2] = {edges[e].a, edges[e].b};
        for (int k = 0; k < 2; k++) {
            int64_t v = ends[k], other = ends[1 - k];
            int64_t *slot = next[2 * v] < 0 ? &next[2 * v] : next[2 * v + 1] < 0 ? &next[2 * v + 1] : NULL;
            if (!slot) {
                status = fin_error(FIN_ERR_INPUT, "%s: vertex %lld has more than two boundary edges (a pinched "
                                   "boundary): cannot follow its free edge", where, (long long)v);
                goto cleanup;
            }
            *slot = other;
        }
    }
    size_t used = 0;
    loops->start[0] = 0;
    for (size_t v0 = 0; v0 < n; v0++) {
        if (seen[v0] || next[2 * v0] < 0)
            continue;
        int64_t prev = -1, v = (int64_t)v0;
        while (!seen[v]) {
            seen[v] = 1;
            loops->vertices[used++] = v;
            int64_t a = next[2 * v], b = next[2 * v + 1];
            if (b < 0) {
                status = fin_error(FIN_ERR_INPUT, "%s: vertex %lld ends an open boundary chain", where,
                                   (long long)v);
                goto cleanup;
            }
            int64_t w = a != prev ? a : b;
            prev = v;
            v = w;
        }
        loops->start[++loops->count] = used;
    }
cleanup:
    fin_free(edges);
    fin_free(next);
    fin_free(seen);
    if (status != FIN_OK)
        fin_boundary_loops_clear(loops);
    return status;
}

/* Shortest distance along a closed curve between arc lengths a and b. */
static double cyclic_gap(const fin_curve *curve, double a, double b)
{
    return fmin(fin_curve_forward_distance(curve, a, b), fin_curve_forward_distance(curve, b, a));
}

/* Distance from the point at arc length s of @p curve to @p annulus. */
static double distance_to(const fin_curve *curve, const fin_curve *annulus, double s)
{
    double x[3], t = 0, d = 0;
    fin_curve_point_at(curve, s, x, NULL);
    fin_curve_project(annulus, x, &t, &d, NULL);
    return d;
}

static int compare_double(const void *x, const void *y)
{
    double a = *(const double *)x, b = *(const double *)y;
    return (a > b) - (a < b);
}

int fin_curve_commissures_nearest_annulus(const fin_curve *curve, const fin_curve *annulus, size_t n,
                                          const char *where, double *s_commissures)
{
    size_t m = fin_curve_control_count(curve);
    double L = fin_curve_length(curve), separation = L / (3.0 * (double)(n ? n : 1));
    double *d = fin_malloc((m ? m : 1) * sizeof *d), *s = fin_malloc((m ? m : 1) * sizeof *s);
    size_t *order = fin_malloc((m ? m : 1) * sizeof *order);
    int status = FIN_OK;
    if (!d || !s || !order) {
        status = fin_error(FIN_ERR_MEMORY, "out of memory (commissure estimate)");
        goto cleanup;
    }
    for (size_t i = 0; i < m; i++) {
        double t = 0;
        fin_curve_project(annulus, fin_curve_control_point(curve, i), &t, &d[i], NULL);
        s[i] = fin_curve_control_arclength(curve, i);
    }
    /* local minima: no point within half the separation lies nearer the annulus */
    size_t k = 0;
    for (size_t i = 0; i < m; i++) {
        int minimum = 1;
        for (size_t j = 0; j < m && minimum; j++)
            if (j != i && cyclic_gap(curve, s[i], s[j]) < 0.5 * separation && (d[j] < d[i] || (d[j] == d[i] && j < i)))
                minimum = 0;
        if (minimum)
            order[k++] = i;
    }
    /* the n deepest, each at least the separation from those taken before */
    for (size_t a = 1; a < k; a++) /* insertion sort by distance (k is small) */
        for (size_t b = a; b > 0 && d[order[b]] < d[order[b - 1]]; b--) {
            size_t t = order[b];
            order[b] = order[b - 1];
            order[b - 1] = t;
        }
    size_t taken = 0;
    for (size_t a = 0; a < k && taken < n; a++) {
        int apart = 1;
        for (size_t b = 0; b < taken && apart; b++)
            apart = cyclic_gap(curve, s[order[a]], s_commissures[b]) >= separation;
        if (apart)
            s_commissures[taken++] = s[order[a]];
    }
    if (taken < n) {
        status = fin_error(FIN_ERR_INPUT, "%s: only %zu places where the free edge comes nearest the annulus, "
                           "%zu commissures to place", where, taken, n);
        goto cleanup;
    }
    /* each to the curve's own nearest point, by golden section over the samples beside it
     * (the sampled minimum alone depends on where the samples fall: a commissure region is
     * flat, and the two frames are sampled differently) */
    for (size_t c = 0; c < n; c++) {
        double h = 2.0 * L / (double)m, lo = s_commissures[c] - h, hi = s_commissures[c] + h;
        const double g = 0.5 * (sqrt(5.0) - 1.0);
        for (int it = 0; it < 60 && hi - lo > 1e-9 * L; it++) {
            double a1 = hi - g * (hi - lo), a2 = lo + g * (hi - lo);
            if (distance_to(curve, annulus, a1) <= distance_to(curve, annulus, a2))
                hi = a2;
            else
                lo = a1;
        }
        s_commissures[c] = fmod(fmod(0.5 * (lo + hi), L) + L, L);
    }
    qsort(s_commissures, n, sizeof *s_commissures, compare_double);
cleanup:
    fin_free(d);
    fin_free(s);
    fin_free(order);
    return status;
}

/* Does @p loop run against @p diastolic_free_edge?  A closed valve's free edge folds into
 * a star, and its vector area may point either way (the Texas healthy valve's did), but
 * its commissures sit next to the annulus: with three or more, their order along the
 * loop against their order along the annulus says which way it runs (the annulus, nearly
 * planar, runs with or against the diastolic free edge by their vector areas).  With
 * fewer, the loop's own vector area decides. */
static int orientation(const fin_curve *loop, const fin_curve *annulus, const fin_curve *diastolic_free_edge,
                       size_t n, const char *where, double *s_commissures, int *reverse)
{
    double a[3], b[3];
    fin_curve_vector_area(diastolic_free_edge, b);
    if (n < 3) {
        fin_curve_vector_area(loop, a);
        *reverse = fin_geom_dot(a, b) < 0;
        return FIN_OK;
    }
    int status = fin_curve_commissures_nearest_annulus(loop, annulus, n, where, s_commissures);
    if (status != FIN_OK)
        return status;
    size_t descents = 0;
    double t_first = 0, t_prev = 0;
    for (size_t k = 0; k <= n; k++) { /* the annulus positions of the commissures in loop order */
        double x[3], t = 0, d = 0;
        if (k < n) {
            fin_curve_point_at(loop, s_commissures[k], x, NULL);
            fin_curve_project(annulus, x, &t, &d, NULL);
        } else
            t = t_first;
        if (k == 0)
            t_first = t;
        else
            descents += t < t_prev;
        t_prev = t;
    }
    if (descents != 1 && descents != n - 1)
        return fin_error(FIN_ERR_INPUT, "%s: the commissures of its free-edge loop come in another order than "
                         "along the annulus: cannot tell which way the loop runs", where);
    fin_curve_vector_area(annulus, a);
    *reverse = (descents == 1) != (fin_geom_dot(a, b) > 0);
    return FIN_OK;
}

int fin_surface_free_edge(const fin_mesh *surface, const fin_curve *annulus, const fin_curve *diastolic_free_edge,
                          size_t n_commissures, const char *where, fin_curve **free_edge, double *s_commissures)
{
    *free_edge = NULL;
    fin_boundary_loops loops;
    int status = fin_surface_boundary_loops(surface, where, &loops);
    if (status != FIN_OK)
        return status;
    double *points = NULL;
    if (loops.count < 2) {
        status = fin_error(FIN_ERR_INPUT, "%s: %zu boundary loop%s; a leaflet surface has at least 2, along the "
                           "annulus and along the free edge", where, loops.count, loops.count == 1 ? "" : "s");
        goto cleanup;
    }
    /* the annulus loop lies nearest the annulus curve; the free edge is the longest of
     * the others (a hole in a segmentation is a short loop, wherever it lies) */
    size_t annulus_loop = 0, best = loops.count;
    double nearest = HUGE_VAL, longest = -1;
    for (size_t k = 0; k < loops.count; k++) {
        double sum = 0;
        for (size_t i = loops.start[k]; i < loops.start[k + 1]; i++) {
            double t = 0, d = 0;
            fin_curve_project(annulus, surface->points + 3 * loops.vertices[i], &t, &d, NULL);
            sum += d;
        }
        double mean = sum / (double)(loops.start[k + 1] - loops.start[k]);
        if (mean < nearest)
            nearest = mean, annulus_loop = k;
    }
    for (size_t k = 0; k < loops.count; k++) {
        double length = 0;
        for (size_t i = loops.start[k]; k != annulus_loop && i < loops.start[k + 1]; i++) {
            size_t j = i + 1 < loops.start[k + 1] ? i + 1 : loops.start[k];
            length += sqrt(fin_geom_distance2(surface->points + 3 * loops.vertices[i],
                                              surface->points + 3 * loops.vertices[j]));
        }
        if (k != annulus_loop && length > longest)
            longest = length, best = k;
    }
    if (loops.count > 2)
        fin_warning("%s: %zu boundary loops; the free edge is taken as the longest one besides the annulus's "
                    "(%.1f mm), the other %zu (holes?) are ignored", where, loops.count, longest, loops.count - 2);
    size_t m = loops.start[best + 1] - loops.start[best];
    points = fin_malloc(3 * (m ? m : 1) * sizeof *points);
    if (!points) {
        status = fin_error(FIN_ERR_MEMORY, "out of memory (free-edge loop)");
        goto cleanup;
    }
    for (size_t i = 0; i < m; i++)
        memcpy(points + 3 * i, surface->points + 3 * loops.vertices[loops.start[best] + i], 3 * sizeof *points);
    status = fin_curve_create(points, m, 1, where, free_edge);
    if (status != FIN_OK)
        goto cleanup;
    int reverse = 0;
    status = orientation(*free_edge, annulus, diastolic_free_edge, n_commissures, where, s_commissures, &reverse);
    if (status != FIN_OK)
        goto cleanup;
    if (reverse) { /* walk it the other way */
        for (size_t i = 0; i < m / 2; i++)
            for (int c = 0; c < 3; c++) {
                double t = points[3 * i + c];
                points[3 * i + c] = points[3 * (m - 1 - i) + c];
                points[3 * (m - 1 - i) + c] = t;
            }
        fin_curve_destroy(free_edge);
        status = fin_curve_create(points, m, 1, where, free_edge);
        if (status != FIN_OK)
            goto cleanup;
    }
    /* (with three or more, orientation() placed them already, on the loop as walked) */
    if (n_commissures > 0 && (n_commissures < 3 || reverse))
        status = fin_curve_commissures_nearest_annulus(*free_edge, annulus, n_commissures, where, s_commissures);
cleanup:
    if (status != FIN_OK)
        fin_curve_destroy(free_edge);
    fin_free(points);
    fin_boundary_loops_clear(&loops);
    return status;
}
