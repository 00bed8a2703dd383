/* target_surface.c: target surfaces from forward results (see target_surface.h).
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#include "target_surface.h"

#include "bvh.h"
#include "curve.h"
#include "geom.h"
#include "log.h"
#include "quality.h"

#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>
#include <math.h>
#include <string.h>

/* Index of the undirected edge (a, b) in the sorted edge list. */
static size_t edge_index(const fin_edge *edges, size_t n, int64_t a, int64_t b)
{
    int64_t lo = a < b ? a : b, hi = a < b ? b : a;
    size_t l = 0, h = n;
    while (l < h) {
        size_t m = (l + h) / 2;
        if (edges[m].a < lo || (edges[m].a == lo && edges[m].b < hi))
            l = m + 1;
        else
            h = m;
    }
    return l;
}

static int add_triangle(fin_mesh *mesh, int64_t a, int64_t b, int64_t c)
{
    int64_t ids[3] = {a, b, c};
    return fin_mesh_add_cell(mesh, FIN_CELL_TRIANGLE, 3, ids);
}

/* Vertex normals (area weighted) and the noise along them. */
static int add_noise(fin_mesh *mesh, double sigma, unsigned long seed)
{
    double *normals = fin_calloc(3 * mesh->n_points + 1, sizeof *normals);
    if (!normals)
        return fin_error(FIN_ERR_MEMORY, "out of memory for normals");
    for (size_t c = 0; c < mesh->n_cells; c++) {
        double n[3];
        fin_cell_normal(mesh, c, n);
        const int64_t *ids = fin_mesh_cell_points(mesh, c);
        for (size_t k = 0; k < fin_mesh_cell_size(mesh, c); k++)
            for (int d = 0; d < 3; d++)
                normals[3 * ids[k] + d] += n[d];
    }
    gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
    if (!rng) {
        fin_free(normals);
        return fin_error(FIN_ERR_MEMORY, "out of memory for the random generator");
    }
    gsl_rng_set(rng, seed);
    for (size_t i = 0; i < mesh->n_points; i++) {
        double *n = normals + 3 * i, len = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        double g = gsl_ran_gaussian(rng, sigma);
        if (len > 0)
            for (int d = 0; d < 3; d++)
                mesh->points[3 * i + d] += g * n[d] / len;
    }
    gsl_rng_free(rng);
    fin_free(normals);
    return FIN_OK;
}

int fin_target_build(const fin_mesh *forward, const fin_target_settings *s, fin_mesh **out,
                     double *min_node_distance)
{
    int status = FIN_OK;
    fin_mesh *deformed = NULL, *target = NULL;
    double *x = NULL, *verts = NULL;
    unsigned char *keep = NULL;
    fin_edge *edges = NULL;
    int64_t *map = NULL, *ring_start = NULL, *ring = NULL, *chain = NULL;
    int *labels = NULL, *node_label = NULL; /* leaflet label per target triangle / per node */
    size_t *source = NULL;                  /* kept cell -> forward cell */
    fin_point_tree *tree = NULL;
    size_t n_edges = 0;
    *out = NULL;
    if (!fin_mesh_point_array(forward, "displacement"))
        return fin_error(FIN_ERR_INPUT, "the forward result has no point array \"displacement\"");
    FIN_TRY(fin_mesh_current_points(forward, &x));
    keep = fin_malloc(forward->n_cells + 1);
    if (!keep)
        FIN_TRY(fin_error(FIN_ERR_MEMORY, "out of memory"));
    memset(keep, 1, forward->n_cells + 1);
    for (size_t r = 0; r < s->n_remove; r++) {
        const fin_array *tag = fin_mesh_cell_array(forward, s->remove[r]);
        if (!tag || tag->type != FIN_ARRAY_INT)
            FIN_TRY(fin_error(FIN_ERR_INPUT, "no int cell array \"%s\" to remove", s->remove[r]));
        for (size_t c = 0; c < forward->n_cells; c++)
            if (tag->ints[c])
                keep[c] = 0;
    }
    /* A copy at the deformed position holding the kept cells only. */
    FIN_TRY(fin_mesh_create(&deformed));
    FIN_TRY(fin_mesh_set_points(deformed, forward->n_points, x));
    for (size_t c = 0; c < forward->n_cells; c++)
        if (keep[c])
            FIN_TRY(fin_mesh_add_cell(deformed, (enum fin_cell_type)forward->cell_types[c],
                                      fin_mesh_cell_size(forward, c), fin_mesh_cell_points(forward, c)));
    if (deformed->n_cells == 0)
        FIN_TRY(fin_error(FIN_ERR_INPUT, "every cell was removed: the target would be empty"));
    FIN_TRY(fin_mesh_create(&target));
    size_t nc = deformed->n_cells, np = deformed->n_points;
    /* The leaflet label of each kept cell and of each node (its first kept cell's), so
     * that every target triangle carries the leaflet it was made from (enforcement can
     * then pull each leaflet onto its own sheet, solver/enforcement.c). */
    const fin_array *leaflet = fin_mesh_cell_array(forward, "leaflet");
    if (leaflet && (leaflet->type != FIN_ARRAY_INT || leaflet->components != 1))
        leaflet = NULL;
    if (leaflet) {
        labels = fin_malloc((4 * nc + 8 * (size_t)deformed->offsets[nc] + 1) * sizeof *labels);
        node_label = fin_malloc((np + 1) * sizeof *node_label);
        if (!labels || !node_label)
            FIN_TRY(fin_error(FIN_ERR_MEMORY, "out of memory"));
        for (size_t i = 0; i < np; i++)
            node_label[i] = -1;
        for (size_t c = 0, kept = 0; c < forward->n_cells; c++) {
            if (!keep[c])
                continue;
            const int64_t *ids = fin_mesh_cell_points(deformed, kept);
            for (size_t k = 0; k < fin_mesh_cell_size(deformed, kept); k++)
                if (node_label[ids[k]] < 0)
                    node_label[ids[k]] = leaflet->ints[c];
            kept++;
        }
    }
    source = fin_malloc((nc + 1) * sizeof *source);
    if (!source)
        FIN_TRY(fin_error(FIN_ERR_MEMORY, "out of memory"));
    for (size_t c = 0, kept = 0; c < forward->n_cells; c++)
        if (keep[c])
            source[kept++] = c;
#define CELL_LABEL(c) (leaflet ? leaflet->ints[source[c]] : 0)
    if (!s->remesh) {
        /* Plain: the FE nodes used by kept cells, renumbered. */
        map = fin_malloc((np + 1) * sizeof *map);
        verts = fin_malloc(3 * (np + 1) * sizeof *verts);
        if (!map || !verts)
            FIN_TRY(fin_error(FIN_ERR_MEMORY, "out of memory"));
        for (size_t i = 0; i < np; i++)
            map[i] = -1;
        size_t nv = 0;
        for (size_t c = 0; c < nc; c++) {
            const int64_t *ids = fin_mesh_cell_points(deformed, c);
            for (size_t k = 0; k < fin_mesh_cell_size(deformed, c); k++)
                if (map[ids[k]] < 0) {
                    map[ids[k]] = (int64_t)nv;
                    memcpy(verts + 3 * nv, x + 3 * ids[k], 3 * sizeof *verts);
                    nv++;
                }
        }
        FIN_TRY(fin_mesh_set_points(target, nv, verts));
        for (size_t c = 0; c < nc; c++) {
            const int64_t *ids = fin_mesh_cell_points(deformed, c);
            FIN_TRY(add_triangle(target, map[ids[0]], map[ids[1]], map[ids[2]]));
            if (labels)
                labels[target->n_cells - 1] = CELL_LABEL(c);
            if (fin_mesh_cell_size(deformed, c) == 4) {
                FIN_TRY(add_triangle(target, map[ids[0]], map[ids[2]], map[ids[3]]));
                if (labels)
                    labels[target->n_cells - 1] = CELL_LABEL(c);
            }
        }
    } else {
        FIN_TRY(fin_mesh_edges(deformed, &edges, &n_edges, NULL));
        /* vertices: cell centres 0..nc-1, then edge midpoints nc..nc+n_edges-1 */
        verts = fin_malloc(3 * (nc + n_edges) * sizeof *verts);
        if (!verts)
            FIN_TRY(fin_error(FIN_ERR_MEMORY, "out of memory"));
        for (size_t c = 0; c < nc; c++)
            fin_cell_centroid(deformed, c, verts + 3 * c);
        for (size_t e = 0; e < n_edges; e++)
            for (int d = 0; d < 3; d++)
                verts[3 * (nc + e) + (size_t)d] = 0.5 * (x[3 * edges[e].a + d] + x[3 * edges[e].b + d]);
        FIN_TRY(fin_mesh_set_points(target, nc + n_edges, verts));
        /* Inner diamonds. */
        for (size_t c = 0; c < nc; c++) {
            const int64_t *ids = fin_mesh_cell_points(deformed, c);
            size_t n = fin_mesh_cell_size(deformed, c);
            for (size_t k = 0; k < n; k++) {
                size_t e0 = edge_index(edges, n_edges, ids[k], ids[(k + 1) % n]);
                size_t e1 = edge_index(edges, n_edges, ids[(k + 1) % n], ids[(k + 2) % n]);
                FIN_TRY(add_triangle(target, (int64_t)c, (int64_t)(nc + e0), (int64_t)(nc + e1)));
                if (labels)
                    labels[target->n_cells - 1] = CELL_LABEL(c);
            }
        }
        /* Corners: per node, the ring of (next-edge midpoint -> prev-edge midpoint) links. */
        ring_start = fin_calloc(np + 1, sizeof *ring_start);
        size_t total = (size_t)deformed->offsets[nc];
        ring = fin_malloc(2 * (total + 1) * sizeof *ring);
        chain = fin_malloc((total + 2) * sizeof *chain);
        if (!ring_start || !ring || !chain)
            FIN_TRY(fin_error(FIN_ERR_MEMORY, "out of memory"));
        for (size_t c = 0; c < nc; c++) {
            const int64_t *ids = fin_mesh_cell_points(deformed, c);
            for (size_t k = 0; k < fin_mesh_cell_size(deformed, c); k++)
                ring_start[ids[k] + 1]++;
        }
        for (size_t i = 0; i < np; i++)
            ring_start[i + 1] += ring_start[i];
        {
            int64_t *fill = fin_calloc(np + 1, sizeof *fill);
            if (!fill)
                FIN_TRY(fin_error(FIN_ERR_MEMORY, "out of memory"));
            for (size_t c = 0; c < nc; c++) {
                const int64_t *ids = fin_mesh_cell_points(deformed, c);
                size_t n = fin_mesh_cell_size(deformed, c);
                for (size_t k = 0; k < n; k++) {
                    int64_t v = ids[k], next = ids[(k + 1) % n], prev = ids[(k + n - 1) % n];
                    int64_t slot = ring_start[v] + fill[v]++;
                    ring[2 * slot] = (int64_t)edge_index(edges, n_edges, v, next);
                    ring[2 * slot + 1] = (int64_t)edge_index(edges, n_edges, v, prev);
                }
            }
            fin_free(fill);
        }
        for (size_t v = 0; v < np; v++) {
            int64_t b = ring_start[v], e = ring_start[v + 1], r = e - b;
            if (r == 0)
                continue;
            /* start: a link whose "from" edge is no link's "to" edge (open fan), else any */
            int64_t start = b;
            for (int64_t i = b; i < e; i++) {
                int found = 0;
                for (int64_t j = b; j < e; j++)
                    if (ring[2 * j + 1] == ring[2 * i])
                        found = 1;
                if (!found) {
                    start = i;
                    break;
                }
            }
            size_t len = 0;
            int64_t cur = start;
            chain[len++] = ring[2 * cur];
            for (int64_t steps = 0; steps < r; steps++) {
                int64_t to = ring[2 * cur + 1];
                if (to == chain[0])
                    break; /* closed ring */
                chain[len++] = to;
                int64_t next = -1;
                for (int64_t j = b; j < e; j++)
                    if (ring[2 * j] == to)
                        next = j;
                if (next < 0)
                    break; /* open fan ends */
                cur = next;
            }
            for (size_t i = 1; i + 1 < len; i++) {
                FIN_TRY(add_triangle(target, (int64_t)(nc + (size_t)chain[0]), (int64_t)(nc + (size_t)chain[i]),
                                     (int64_t)(nc + (size_t)chain[i + 1])));
                if (labels)
                    labels[target->n_cells - 1] = node_label[v];
            }
        }
    }
#undef CELL_LABEL
    if (labels) {
        fin_array *out_labels = NULL;
        FIN_TRY(fin_mesh_add_cell_array(target, "leaflet", FIN_ARRAY_INT, 1, &out_labels));
        memcpy(out_labels->ints, labels, target->n_cells * sizeof *labels);
    }
    if (s->noise_sigma > 0)
        FIN_TRY(add_noise(target, s->noise_sigma, s->seed));
    if (min_node_distance) {
        double best = HUGE_VAL;
        FIN_TRY(fin_point_tree_create(forward->n_points, x, NULL, &tree));
        for (size_t i = 0; i < target->n_points; i++) {
            double d2 = 0;
            if (fin_point_tree_nearest(tree, target->points + 3 * i, &d2) >= 0 && d2 < best)
                best = d2;
        }
        *min_node_distance = sqrt(best);
    }
    json_decref(target->metadata);
    target->metadata = json_deep_copy(forward->metadata);
    if (!target->metadata)
        FIN_TRY(fin_error(FIN_ERR_MEMORY, "out of memory for metadata"));
    *out = target;
    target = NULL;
cleanup:
    fin_point_tree_destroy(&tree);
    fin_mesh_destroy(&deformed);
    fin_mesh_destroy(&target);
    fin_free(x);
    fin_free(verts);
    fin_free(keep);
    fin_free(edges);
    fin_free(map);
    fin_free(ring_start);
    fin_free(ring);
    fin_free(chain);
    fin_free(labels);
    fin_free(node_label);
    fin_free(source);
    return status;
}

int fin_target_carry_curve(const fin_mesh *forward, const fin_markup *curve, const char *where, fin_markup **out,
                           double *max_off)
{
    *out = NULL;
    const fin_array *u = fin_mesh_point_array(forward, "displacement");
    const fin_array *fe = fin_mesh_point_array(forward, "free_edge");
    if (!u || u->components != 3 || u->type != FIN_ARRAY_REAL)
        return fin_error(FIN_ERR_INPUT, "%s: no 3-component point array \"displacement\" to carry the curve with", where);
    if (!fe || fe->type != FIN_ARRAY_INT)
        return fin_error(FIN_ERR_INPUT, "%s: no int point array \"free_edge\" (a finesse-loft mesh's tag)", where);
    double *moved = fin_malloc((curve->n_points ? curve->n_points : 1) * 3 * sizeof *moved);
    if (!moved)
        return fin_error(FIN_ERR_MEMORY, "out of memory");
    double worst = 0;
    int status = FIN_OK;
    for (size_t j = 0; j < curve->n_points; j++) {
        const double *p = curve->points + 3 * j;
        double best = HUGE_VAL;
        for (size_t c = 0; c < forward->n_cells; c++) {
            int64_t o = forward->offsets[c], n = forward->offsets[c + 1] - o;
            for (int64_t k = 0; k < n; k++) {
                int64_t a = forward->connectivity[o + k], b = forward->connectivity[o + (k + 1) % n];
                if (!fe->ints[a] || !fe->ints[b])
                    continue;
                const double *xa = forward->points + 3 * a, *xb = forward->points + 3 * b;
                double e[3] = {xb[0] - xa[0], xb[1] - xa[1], xb[2] - xa[2]};
                double r[3] = {p[0] - xa[0], p[1] - xa[1], p[2] - xa[2]};
                double ee = fin_geom_dot(e, e), t = ee > 0 ? fin_geom_dot(r, e) / ee : 0;
                t = t < 0 ? 0 : t > 1 ? 1 : t; /* the closest point of the segment */
                double q[3] = {xa[0] + t * e[0], xa[1] + t * e[1], xa[2] + t * e[2]};
                double d = sqrt(fin_geom_distance2(q, p));
                if (d < best) {
                    best = d;
                    for (int i = 0; i < 3; i++)
                        moved[3 * j + i] = p[i] + (1 - t) * u->reals[3 * a + i] + t * u->reals[3 * b + i];
                }
            }
        }
        if (!isfinite(best)) {
            status = fin_error(FIN_ERR_INPUT, "%s: no mesh edge with both nodes on the free edge to carry the curve on",
                               where);
            break;
        }
        if (best > worst)
            worst = best;
    }
    if (status == FIN_OK)
        status = fin_markup_create(curve->type, curve->name, curve->n_points, moved,
                                   (const char *const *)curve->labels, out);
    fin_free(moved);
    if (max_off)
        *max_off = worst;
    return status;
}

typedef struct node_stop {
    double s;  /* arc length along the diastolic curve, mm */
    size_t id; /* mesh node */
} node_stop;

static int by_arclength(const void *a, const void *b)
{
    double x = ((const node_stop *)a)->s, y = ((const node_stop *)b)->s;
    return (x > y) - (x < y);
}

int fin_target_densify_curve(const fin_mesh *forward, const fin_markup *curve, const char *where, fin_markup **out)
{
    *out = NULL;
    if (curve->type == FIN_MARKUP_POINT_LIST)
        return fin_error(FIN_ERR_INPUT, "%s: a point list, not a curve, cannot be densified", where);
    const fin_array *fe = fin_mesh_point_array(forward, "free_edge");
    if (!fe || fe->type != FIN_ARRAY_INT)
        return fin_error(FIN_ERR_INPUT, "%s: no int point array \"free_edge\" (a finesse-loft mesh's tag)", where);
    fin_curve *c = NULL;
    int status = fin_curve_create(curve->points, curve->n_points, curve->type == FIN_MARKUP_CLOSED_CURVE, where, &c);
    if (status != FIN_OK)
        return status;
    node_stop *stops = fin_malloc((forward->n_points + 1) * sizeof *stops);
    double *points = fin_malloc(3 * (forward->n_points + 1) * sizeof *points);
    if (!stops || !points) {
        status = fin_error(FIN_ERR_MEMORY, "out of memory");
        goto cleanup;
    }
    size_t n = 0;
    double length = fin_curve_length(c);
    for (size_t p = 0; p < forward->n_points; p++) {
        if (!fe->ints[p])
            continue;
        double s, d;
        fin_curve_project(c, forward->points + 3 * p, &s, &d, NULL);
        if (d > FIN_TARGET_CURVE_TOLERANCE)
            continue; /* a free-edge node of another curve (or far off this one) */
        if (fin_curve_closed(c) && s >= length * (1 - 1e-9))
            s -= length; /* the start node, projected onto the closing end */
        stops[n++] = (node_stop){s, p};
    }
    if (n < 3) {
        status = fin_error(FIN_ERR_INPUT, "%s: %zu mesh nodes tagged free_edge lie within %.2f mm of the curve (at "
                           "least 3 needed; was the mesh lofted from it?)", where, n, FIN_TARGET_CURVE_TOLERANCE);
        goto cleanup;
    }
    qsort(stops, n, sizeof *stops, by_arclength);
    for (size_t k = 0; k < n; k++)
        memcpy(points + 3 * k, forward->points + 3 * stops[k].id, 3 * sizeof *points);
    status = fin_markup_create(curve->type, curve->name, n, points, NULL, out);
cleanup:
    fin_curve_destroy(&c);
    fin_free(stops);
    fin_free(points);
    return status;
}
