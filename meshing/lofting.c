/* lofting.c: lofted valve meshes, the O-grid disc, orientation and region tags
 * (see lofting.h for the method).
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#include "lofting.h"

#include "log.h"
#include "quality.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static double dot3(const double *a, const double *b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
static double dist3(const double *a, const double *b)
{
    double d[3] = {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
    return sqrt(dot3(d, d));
}

void fin_loft_settings_default(fin_loft_settings *s)
{
    memset(s, 0, sizeof *s);
    s->element_size = 1.0;
    s->commissure_band = 3.0;
    s->coaptation_band = 3.0;
    s->belly_fraction = 0.5;
}

/* ------------------------------------------------------------------------ */
/* commissures and directions                                               */

int fin_commissures_locate(const fin_curve *curve, const double *points, size_t n,
                           const char *const *labels, double tolerance, const char *where,
                           double *arclength)
{
    for (size_t i = 0; i < n; i++) {
        double d = 0;
        fin_curve_project(curve, points + 3 * i, &arclength[i], &d, NULL);
        if (!(d <= tolerance)) {
            if (labels && labels[i] && labels[i][0])
                return fin_error(FIN_ERR_INPUT,
                                 "%s: commissure %zu (\"%s\") is %.3f mm off its curve (tolerance %.3f mm)",
                                 where, i + 1, labels[i], d, tolerance);
            return fin_error(FIN_ERR_INPUT,
                             "%s: commissure %zu is %.3f mm off its curve (tolerance %.3f mm)", where,
                             i + 1, d, tolerance);
        }
    }
    return FIN_OK;
}

typedef struct sort_item {
    double key;
    size_t index;
} sort_item;

static int sort_item_compare(const void *x, const void *y)
{
    const sort_item *a = x, *b = y;
    return a->key < b->key ? -1 : a->key > b->key ? 1 : 0;
}

static int labels_usable(const char *const *labels, size_t n)
{
    if (!labels)
        return 0;
    for (size_t i = 0; i < n; i++)
        if (!labels[i] || !labels[i][0])
            return 0;
    for (size_t i = 0; i < n; i++)
        for (size_t j = i + 1; j < n; j++)
            if (strcmp(labels[i], labels[j]) == 0)
                return 0;
    return 1;
}

int fin_commissures_order(const fin_curve *annulus, double *sA, const char *const *labels_a,
                          const fin_curve *free_edge, double *sF, const char *const *labels_f,
                          size_t n, size_t *order_out)
{
    int status = FIN_OK;
    sort_item *items = fin_malloc((n ? n : 1) * sizeof *items);
    double *a_copy = fin_malloc((n ? n : 1) * sizeof *a_copy);
    double *f_copy = fin_malloc((n ? n : 1) * sizeof *f_copy);
    size_t *f_order = fin_malloc((n ? n : 1) * sizeof *f_order);
    size_t *a_order = fin_malloc((n ? n : 1) * sizeof *a_order);
    if (!items || !a_copy || !f_copy || !f_order || !a_order)
        FIN_TRY(fin_error(FIN_ERR_MEMORY, "out of memory ordering commissures"));
    if (n == 0)
        goto cleanup;
    memcpy(a_copy, sA, n * sizeof *sA);
    memcpy(f_copy, sF, n * sizeof *sF);
    for (size_t i = 0; i < n; i++) {
        items[i].key = fin_curve_forward_distance(annulus, sA[0], sA[i]);
        items[i].index = i;
    }
    qsort(items, n, sizeof *items, sort_item_compare);
    for (size_t j = 0; j < n; j++) {
        a_order[j] = items[j].index;
        if (j > 0 && !(items[j].key > items[j - 1].key))
            FIN_TRY(fin_error(FIN_ERR_INPUT, "two commissures project to the same annulus point"));
    }
    if (labels_usable(labels_a, n) && labels_usable(labels_f, n)) {
        for (size_t j = 0; j < n; j++) {
            size_t ia = a_order[j], found = n;
            for (size_t i = 0; i < n; i++)
                if (strcmp(labels_a[ia], labels_f[i]) == 0)
                    found = i;
            if (found == n)
                FIN_TRY(fin_error(FIN_ERR_INPUT,
                                  "commissure \"%s\" is on the annulus but not on the free edge",
                                  labels_a[ia]));
            f_order[j] = found;
        }
    } else {
        /* Sort free-edge commissures along the free edge, pick the cyclic shift
         * that best matches the annulus ones. */
        for (size_t i = 0; i < n; i++) {
            items[i].key = fin_curve_forward_distance(free_edge, sF[0], sF[i]);
            items[i].index = i;
        }
        qsort(items, n, sizeof *items, sort_item_compare);
        double best = HUGE_VAL;
        size_t best_shift = 0;
        for (size_t shift = 0; shift < n; shift++) {
            double sum = 0;
            for (size_t j = 0; j < n; j++) {
                double pa[3], pf[3];
                fin_curve_point_at(annulus, sA[a_order[j]], pa, NULL);
                fin_curve_point_at(free_edge, sF[items[(j + shift) % n].index], pf, NULL);
                sum += dist3(pa, pf);
            }
            if (sum < best) {
                best = sum;
                best_shift = shift;
            }
        }
        for (size_t j = 0; j < n; j++)
            f_order[j] = items[(j + best_shift) % n].index;
    }
    for (size_t j = 0; j < n; j++) {
        sA[j] = a_copy[a_order[j]];
        sF[j] = f_copy[f_order[j]];
    }
    /* The matched free-edge commissures must come in the same cyclic order. */
    if (n >= 3) {
        int increasing = 1, decreasing = 1;
        for (size_t j = 1; j < n; j++) {
            double dj = fin_curve_forward_distance(free_edge, sF[0], sF[j]);
            double dp = j > 1 ? fin_curve_forward_distance(free_edge, sF[0], sF[j - 1]) : 0;
            if (!(dj > dp))
                increasing = 0;
            if (!(j == 1 || dj < dp))
                decreasing = 0;
        }
        if (!increasing) {
            if (decreasing)
                FIN_TRY(fin_error(FIN_ERR_INPUT,
                                  "the commissures come in reverse order along the free edge: the "
                                  "annulus and free-edge curves run in opposite directions"));
            FIN_TRY(fin_error(FIN_ERR_INPUT,
                              "the commissures come in a different order along the free edge than "
                              "along the annulus"));
        }
    }
    if (order_out)
        memcpy(order_out, a_order, n * sizeof *a_order);
cleanup:
    fin_free(items);
    fin_free(a_copy);
    fin_free(f_copy);
    fin_free(f_order);
    fin_free(a_order);
    return status;
}

int fin_curves_check_direction(const fin_curve *annulus, const fin_curve *free_edge, const char *where)
{
    if (fin_curve_closed(annulus) != fin_curve_closed(free_edge))
        return fin_error(FIN_ERR_INPUT, "%s: one curve is closed and the other open", where);
    if (fin_curve_closed(annulus)) {
        double a[3], f[3];
        fin_curve_vector_area(annulus, a);
        fin_curve_vector_area(free_edge, f);
        if (dot3(a, f) < 0)
            return fin_error(FIN_ERR_INPUT,
                             "%s: the annulus and free-edge curves run in opposite directions "
                             "(define both in the same direction, as the paper's Appendix B asks)",
                             where);
        return FIN_OK;
    }
    double a0[3], a1[3], f0[3], f1[3];
    fin_curve_point_at(annulus, 0, a0, NULL);
    fin_curve_point_at(annulus, fin_curve_length(annulus), a1, NULL);
    fin_curve_point_at(free_edge, 0, f0, NULL);
    fin_curve_point_at(free_edge, fin_curve_length(free_edge), f1, NULL);
    if (dist3(a0, f0) + dist3(a1, f1) > dist3(a0, f1) + dist3(a1, f0))
        return fin_error(FIN_ERR_INPUT,
                         "%s: the annulus and free-edge curves run in opposite directions (the "
                         "annulus starts nearer the free edge's end)",
                         where);
    return FIN_OK;
}

void fin_atrium_direction(const fin_curve *annulus, const fin_curve *free_edge, double atrium[3])
{
    fin_curve_vector_area(annulus, atrium);
    double n = sqrt(dot3(atrium, atrium));
    if (n > 0)
        for (int k = 0; k < 3; k++)
            atrium[k] /= n;
    if (free_edge) {
        double ca[3], cf[3];
        fin_curve_centroid(annulus, ca);
        fin_curve_centroid(free_edge, cf);
        double d[3] = {cf[0] - ca[0], cf[1] - ca[1], cf[2] - ca[2]};
        if (dot3(d, atrium) > 0)
            for (int k = 0; k < 3; k++)
                atrium[k] = -atrium[k];
    }
}

/* ------------------------------------------------------------------------ */
/* orientation                                                              */

static void reverse_cell(fin_mesh *mesh, size_t c)
{
    int64_t *ids = mesh->connectivity + mesh->offsets[c];
    size_t n = fin_mesh_cell_size(mesh, c);
    /* keep the first point, reverse the rest */
    for (size_t i = 1, j = n - 1; i < j; i++, j--) {
        int64_t t = ids[i];
        ids[i] = ids[j];
        ids[j] = t;
    }
}

int fin_mesh_orient(fin_mesh *mesh, const double atrium[3])
{
    int status = FIN_OK;
    fin_edge *edges = NULL;
    size_t n_edges = 0, nonmanifold = 0;
    int64_t *adj_start = NULL, *adj = NULL, *queue = NULL;
    signed char *flip = NULL;
    FIN_TRY(fin_mesh_edges(mesh, &edges, &n_edges, &nonmanifold));
    size_t nc = mesh->n_cells;
    adj_start = fin_calloc(nc + 1, sizeof *adj_start);
    adj = fin_malloc((2 * n_edges + 1) * sizeof *adj);
    queue = fin_malloc((nc + 1) * sizeof *queue);
    flip = fin_calloc(nc + 1, 1);
    if (!adj_start || !adj || !queue || !flip)
        FIN_TRY(fin_error(FIN_ERR_MEMORY, "out of memory orienting the mesh"));
    /* Cell adjacency through interior edges: adj holds the edge index. */
    for (size_t e = 0; e < n_edges; e++)
        if (edges[e].cell[1] >= 0) {
            adj_start[edges[e].cell[0] + 1]++;
            adj_start[edges[e].cell[1] + 1]++;
        }
    for (size_t c = 0; c < nc; c++)
        adj_start[c + 1] += adj_start[c];
    {
        int64_t *fill = fin_calloc(nc + 1, sizeof *fill);
        if (!fill)
            FIN_TRY(fin_error(FIN_ERR_MEMORY, "out of memory orienting the mesh"));
        for (size_t e = 0; e < n_edges; e++)
            if (edges[e].cell[1] >= 0)
                for (int s = 0; s < 2; s++) {
                    int64_t c = edges[e].cell[s];
                    adj[adj_start[c] + fill[c]++] = (int64_t)e;
                }
        fin_free(fill);
    }
    /* Breadth-first propagation: flip[c] = 1 keep, -1 reverse, 0 unvisited. */
    for (size_t seed = 0; seed < nc; seed++) {
        if (flip[seed])
            continue;
        flip[seed] = 1;
        size_t head = 0, tail = 0;
        queue[tail++] = (int64_t)seed;
        while (head < tail) {
            int64_t c = queue[head++];
            for (int64_t k = adj_start[c]; k < adj_start[c + 1]; k++) {
                const fin_edge *e = &edges[adj[k]];
                int side = e->cell[0] == c ? 0 : 1;
                int64_t other = e->cell[1 - side];
                int c_forward = e->forward[side] ^ (flip[c] < 0);
                int want = c_forward ? -1 : 1; /* other must traverse the edge the other way */
                int have = e->forward[1 - side] ? 1 : -1;
                signed char need = (signed char)(want == have ? 1 : -1);
                if (!flip[other]) {
                    flip[other] = need;
                    queue[tail++] = other;
                } else if (flip[other] != need) {
                    FIN_TRY(fin_error(FIN_ERR_INPUT,
                                      "the surface is not orientable (cells %lld and %lld)",
                                      (long long)c, (long long)other));
                }
            }
        }
    }
    for (size_t c = 0; c < nc; c++)
        if (flip[c] < 0)
            reverse_cell(mesh, c);
    /* Global direction: an area-weighted vote of the cells' normals toward a point P on
     * the atrial side, P = centroid + 2 L atrium (L the RMS distance of the points from
     * their centroid): a flat or bowl-shaped leaflet's atrial normal points up to it, an
     * open curtain's (hanging along the axis) inward and up.  (The sum of n . atrium
     * alone is the vector area, fixed by the boundary curves: for an open imported valve
     * it nearly vanished -- +1.7 mm^2 of ~3000 on the Texas diseased valve, which was
     * oriented with its atrial face outward, so that the ventricular pressure opened it.) */
    double centre[3] = {0, 0, 0}, spread = 0;
    for (size_t p = 0; p < mesh->n_points; p++)
        for (int k = 0; k < 3; k++)
            centre[k] += mesh->points[3 * p + k] / (double)mesh->n_points;
    for (size_t p = 0; p < mesh->n_points; p++)
        spread += dist3(mesh->points + 3 * p, centre) * dist3(mesh->points + 3 * p, centre);
    spread = mesh->n_points ? sqrt(spread / (double)mesh->n_points) : 0.0;
    double target[3];
    for (int k = 0; k < 3; k++)
        target[k] = centre[k] + 2.0 * spread * atrium[k];
    double sum = 0;
    for (size_t c = 0; c < nc; c++) {
        double n[3], cc[3] = {0, 0, 0}, d[3];
        fin_cell_normal(mesh, c, n); /* the vector area */
        const int64_t *ids = mesh->connectivity + mesh->offsets[c];
        size_t m = fin_mesh_cell_size(mesh, c);
        for (size_t i = 0; i < m; i++)
            for (int k = 0; k < 3; k++)
                cc[k] += mesh->points[3 * ids[i] + k] / (double)m;
        for (int k = 0; k < 3; k++)
            d[k] = target[k] - cc[k];
        double area = sqrt(dot3(n, n)), s = dot3(n, d);
        sum += s > 0 ? area : s < 0 ? -area : 0.0;
    }
    if (sum < 0)
        for (size_t c = 0; c < nc; c++)
            reverse_cell(mesh, c);
cleanup:
    fin_free(edges);
    fin_free(adj_start);
    fin_free(adj);
    fin_free(queue);
    fin_free(flip);
    return status;
}

/* ------------------------------------------------------------------------ */
/* tags                                                                     */

static int add_set_from_flags(fin_mesh *mesh, int point_set, const char *name, const int *flags,
                              size_t n, int value)
{
    int64_t *ids = fin_malloc((n ? n : 1) * sizeof *ids);
    if (!ids)
        return fin_error(FIN_ERR_MEMORY, "out of memory for set %s", name);
    size_t k = 0;
    for (size_t i = 0; i < n; i++)
        if (flags[i] == value)
            ids[k++] = (int64_t)i;
    int status = point_set ? fin_mesh_add_node_set(mesh, name, k, ids)
                           : fin_mesh_add_cell_set(mesh, name, k, ids);
    fin_free(ids);
    return status;
}

int fin_tags_apply(fin_mesh *mesh, const fin_cell_coordinates *cells, const int *annulus,
                   const int *free_edge, const fin_loft_settings *s, int disc)
{
    fin_array *a_ann = NULL, *a_free = NULL, *a_leaf = NULL, *a_com = NULL, *a_coap = NULL,
              *a_belly = NULL;
    FIN_CALL(fin_mesh_add_point_array(mesh, "annulus", FIN_ARRAY_INT, 1, &a_ann));
    FIN_CALL(fin_mesh_add_point_array(mesh, "free_edge", FIN_ARRAY_INT, 1, &a_free));
    for (size_t i = 0; i < mesh->n_points; i++) {
        a_ann->ints[i] = annulus[i] ? 1 : 0;
        a_free->ints[i] = free_edge[i] ? 1 : 0;
    }
    FIN_CALL(fin_mesh_add_cell_array(mesh, "leaflet", FIN_ARRAY_INT, 1, &a_leaf));
    FIN_CALL(fin_mesh_add_cell_array(mesh, "commissure", FIN_ARRAY_INT, 1, &a_com));
    FIN_CALL(fin_mesh_add_cell_array(mesh, "coaptation", FIN_ARRAY_INT, 1, &a_coap));
    FIN_CALL(fin_mesh_add_cell_array(mesh, "belly", FIN_ARRAY_INT, 1, &a_belly));
    int max_leaflet = 0;
    double half = 0.5 * s->belly_fraction;
    for (size_t c = 0; c < mesh->n_cells; c++) {
        const fin_cell_coordinates *x = &cells[c];
        a_leaf->ints[c] = x->leaflet;
        if (x->leaflet > max_leaflet)
            max_leaflet = x->leaflet;
        a_com->ints[c] = x->commissure_distance <= s->commissure_band;
        a_coap->ints[c] = x->free_edge_distance <= s->coaptation_band;
        int central = disc ? x->v <= s->belly_fraction
                           : fabs(x->q - 0.5) <= half && fabs(x->v - 0.5) <= half;
        a_belly->ints[c] = central && !a_com->ints[c] && !a_coap->ints[c];
    }
    FIN_CALL(add_set_from_flags(mesh, 1, "annulus", a_ann->ints, mesh->n_points, 1));
    FIN_CALL(add_set_from_flags(mesh, 1, "free_edge", a_free->ints, mesh->n_points, 1));
    for (int l = 1; l <= max_leaflet; l++) {
        char name[32];
        snprintf(name, sizeof name, "leaflet_%d", l);
        FIN_CALL(add_set_from_flags(mesh, 0, name, a_leaf->ints, mesh->n_cells, l));
    }
    FIN_CALL(add_set_from_flags(mesh, 0, "commissure", a_com->ints, mesh->n_cells, 1));
    FIN_CALL(add_set_from_flags(mesh, 0, "coaptation", a_coap->ints, mesh->n_cells, 1));
    FIN_CALL(add_set_from_flags(mesh, 0, "belly", a_belly->ints, mesh->n_cells, 1));
    return FIN_OK;
}

/* ------------------------------------------------------------------------ */
/* sliding smoothing on the ruled surface                                   */

/* The ruled surface of one segment: S(q, v) = (1 - v) A(sA + q LA) + v F(sF + q LF). */
typedef struct ruled_surface {
    const fin_curve *annulus, *free_edge;
    const double *sA, *sF, *LA, *LF;
} ruled_surface;

static void ruled_eval(const ruled_surface *rs, size_t j, double q, double v, double S[3], double Sq[3],
                       double Sv[3])
{
    double a[3], ta[3], f[3], tf[3];
    fin_curve_point_at(rs->annulus, rs->sA[j] + q * rs->LA[j], a, ta);
    fin_curve_point_at(rs->free_edge, rs->sF[j] + q * rs->LF[j], f, tf);
    for (int d = 0; d < 3; d++) {
        S[d] = (1 - v) * a[d] + v * f[d];
        Sq[d] = (1 - v) * ta[d] * rs->LA[j] + v * tf[d] * rs->LF[j];
        Sv[d] = f[d] - a[d];
    }
}

/* Laplacian smoothing of the nodes off the annulus and the commissure rulings,
 * each moved half-way to its neighbours' mean and put back onto the ruled
 * surface (Gauss-Newton on its q, v; free-edge nodes keep v = 1 and slide along
 * the free edge).  q stays between the left and right neighbours' and v between
 * the lower and upper ones', so the parameter grid stays monotone and no cell
 * can fold. */
static void smooth_ruled(const ruled_surface *rs, size_t N, size_t m, const int *col_seg,
                         const double *col_q, int iterations, double *xyz, double *nq, double *nv)
{
    const double omega = 0.5;
    for (int it = 0; it < iterations; it++)
        for (size_t r = 1; r <= m; r++)
            for (size_t c = 0; c < N; c++) {
                if (col_q[c] == 0)
                    continue; /* commissure ruling */
                size_t p = r * N + c, cl = (c + N - 1) % N, cr = (c + 1) % N;
                size_t j = (size_t)col_seg[c];
                size_t nb[4] = {r * N + cl, r * N + cr, (r - 1) * N + c, r < m ? (r + 1) * N + c : p};
                int count = r < m ? 4 : 3;
                double target[3] = {0, 0, 0};
                for (int k = 0; k < count; k++)
                    for (int d = 0; d < 3; d++)
                        target[d] += xyz[3 * nb[k] + (size_t)d] / count;
                double goal[3];
                for (int d = 0; d < 3; d++)
                    goal[d] = xyz[3 * p + (size_t)d] + omega * (target[d] - xyz[3 * p + (size_t)d]);
                double qlo = nq[nb[0]]; /* the left neighbour is in this segment (maybe its q = 0 ruling) */
                double qhi = col_q[cr] == 0 ? 1 : nq[nb[1]];
                double vlo = nv[nb[2]], vhi = r < m ? nv[nb[3]] : 1;
                double q = nq[p], v = nv[p];
                for (int gn = 0; gn < 4; gn++) {
                    double S[3], Sq[3], Sv[3], R[3];
                    ruled_eval(rs, j, q, v, S, Sq, Sv);
                    for (int d = 0; d < 3; d++)
                        R[d] = S[d] - goal[d];
                    double a11 = dot3(Sq, Sq), a12 = dot3(Sq, Sv), a22 = dot3(Sv, Sv);
                    double b1 = -dot3(Sq, R), b2 = -dot3(Sv, R), dq = 0, dv = 0;
                    if (r == m) {
                        dq = a11 > 0 ? b1 / a11 : 0;
                    } else {
                        double det = a11 * a22 - a12 * a12;
                        if (!(det > 1e-14 * a11 * a22))
                            break;
                        dq = (a22 * b1 - a12 * b2) / det;
                        dv = (a11 * b2 - a12 * b1) / det;
                    }
                    q += dq;
                    v += dv;
                }
                /* keep the parameter grid monotone (10 % margins) */
                double gq = 0.1 * (qhi - qlo), gv = 0.1 * (vhi - vlo);
                if (!(q > qlo + gq))
                    q = qlo + gq;
                if (!(q < qhi - gq))
                    q = qhi - gq;
                if (r < m) {
                    if (!(v > vlo + gv))
                        v = vlo + gv;
                    if (!(v < vhi - gv))
                        v = vhi - gv;
                } else
                    v = 1;
                double S[3], Sq[3], Sv[3];
                ruled_eval(rs, j, q, v, S, Sq, Sv);
                memcpy(xyz + 3 * p, S, sizeof S);
                nq[p] = q;
                nv[p] = v;
            }
}

/* Smallest corner scaled Jacobian of the structured grid's quads (positions xyz). */
static double grid_min_jacobian(fin_mesh *mesh, double *xyz)
{
    double *keep = mesh->points;
    mesh->points = xyz;
    fin_mesh_quality q;
    double result = fin_mesh_quality_compute(mesh, &q) == FIN_OK ? q.min_scaled_jacobian : -HUGE_VAL;
    mesh->points = keep;
    return result;
}

/* ------------------------------------------------------------------------ */
/* structured lofts                                                         */

/* One structured patch: columns x rows of nodes, node (i, r) at base + r*cols + i
 * (wrap: column cols maps to column 0). */
static int add_patch_cells(fin_mesh *mesh, size_t base, size_t cols, size_t rows, int wrap)
{
    size_t cell_cols = wrap ? cols : cols - 1;
    for (size_t r = 0; r + 1 < rows; r++)
        for (size_t i = 0; i < cell_cols; i++) {
            size_t i1 = wrap ? (i + 1) % cols : i + 1;
            int64_t ids[4] = {(int64_t)(base + r * cols + i), (int64_t)(base + r * cols + i1),
                              (int64_t)(base + (r + 1) * cols + i1),
                              (int64_t)(base + (r + 1) * cols + i)};
            FIN_CALL(fin_mesh_add_cell(mesh, FIN_CELL_QUAD, 4, ids));
        }
    return FIN_OK;
}

static size_t count_from_size(double length, double size, size_t minimum)
{
    double n = ceil(length / size - 1e-9);
    if (!(n >= (double)minimum))
        n = (double)minimum;
    if (n > 1e6)
        n = 1e6;
    return (size_t)n;
}

int fin_loft_valve(const fin_curve *annulus, const fin_curve *free_edge, const double *sA,
                   const double *sF, size_t k, const fin_loft_settings *s, fin_mesh **out)
{
    int status = FIN_OK;
    fin_mesh *mesh = NULL;
    size_t *ncol = NULL;
    double *colA = NULL, *colF = NULL, *xyz = NULL;
    int *ann = NULL, *fre = NULL;
    fin_cell_coordinates *cc = NULL;
    int *col_seg = NULL;
    double *col_q = NULL, *nq = NULL, *nv = NULL, *smoothed = NULL;
    *out = NULL;
    if (k < 1)
        return fin_error(FIN_ERR_INPUT, "a closed valve loft needs at least one commissure");
    ncol = fin_calloc(k, sizeof *ncol);
    double *LA = fin_calloc(2 * k, sizeof *LA);
    if (!ncol || !LA) {
        fin_free(ncol);
        fin_free(LA);
        return fin_error(FIN_ERR_MEMORY, "out of memory lofting");
    }
    double *LF = LA + k;
    double total_avg = 0;
    for (size_t j = 0; j < k; j++) {
        LA[j] = k == 1 ? fin_curve_length(annulus) : fin_curve_forward_distance(annulus, sA[j], sA[(j + 1) % k]);
        LF[j] = k == 1 ? fin_curve_length(free_edge)
                       : fin_curve_forward_distance(free_edge, sF[j], sF[(j + 1) % k]);
        total_avg += 0.5 * (LA[j] + LF[j]);
    }
    /* Rulings sampled along each segment: the longest sets the row count. */
    enum { NS = 256 };
    double *ruling = fin_malloc(k * (NS + 1) * sizeof *ruling);
    if (!ruling)
        FIN_TRY(fin_error(FIN_ERR_MEMORY, "out of memory lofting"));
    double max_ruling = 0;
    for (size_t j = 0; j < k; j++)
        for (size_t i = 0; i <= NS; i++) {
            double q = (double)i / NS, pa[3], pf[3];
            fin_curve_point_at(annulus, sA[j] + q * LA[j], pa, NULL);
            fin_curve_point_at(free_edge, sF[j] + q * LF[j], pf, NULL);
            ruling[j * (NS + 1) + i] = dist3(pa, pf);
            if (ruling[j * (NS + 1) + i] > max_ruling)
                max_ruling = ruling[j * (NS + 1) + i];
        }
    size_t m = s->radial > 0 ? (size_t)s->radial : count_from_size(max_ruling, s->element_size, 2);
    /* Columns: uniform in q when a count is given; else node density
     * L / delta(q) with delta = min(h, 2 H(q) / m), so that cells stay within an
     * aspect ratio of about 2 where the leaflet is low (commissures). */
    size_t N = 0;
    double *cumulative = fin_malloc(k * (NS + 1) * sizeof *cumulative);
    if (!cumulative) {
        fin_free(ruling);
        FIN_TRY(fin_error(FIN_ERR_MEMORY, "out of memory lofting"));
    }
    for (size_t j = 0; j < k; j++) {
        double Lmax = LA[j] > LF[j] ? LA[j] : LF[j], *G = cumulative + j * (NS + 1);
        G[0] = 0;
        for (size_t i = 1; i <= NS; i++) {
            double g[2];
            for (int e = 0; e < 2; e++) {
                double H = ruling[j * (NS + 1) + i - 1 + (size_t)e];
                double delta = 2 * H / (double)m;
                if (delta > s->element_size)
                    delta = s->element_size;
                if (delta < 1e-3 * s->element_size)
                    delta = 1e-3 * s->element_size;
                g[e] = Lmax / delta;
            }
            G[i] = G[i - 1] + 0.5 * (g[0] + g[1]) / NS;
        }
        if (s->circumferential > 0)
            ncol[j] = count_from_size(0.5 * (LA[j] + LF[j]), total_avg / s->circumferential, 2);
        else
            ncol[j] = count_from_size(G[NS], 1.0, 2);
        N += ncol[j];
    }
    colA = fin_malloc(3 * N * sizeof *colA);
    colF = fin_malloc(3 * N * sizeof *colF);
    col_seg = fin_malloc(N * sizeof *col_seg);
    col_q = fin_malloc((N + 1) * sizeof *col_q);
    if (!colA || !colF || !col_seg || !col_q) {
        fin_free(ruling);
        fin_free(cumulative);
        FIN_TRY(fin_error(FIN_ERR_MEMORY, "out of memory lofting"));
    }
    size_t c = 0;
    for (size_t j = 0; j < k; j++) {
        const double *G = cumulative + j * (NS + 1);
        size_t seg = 0;
        for (size_t i = 0; i < ncol[j]; i++, c++) {
            double q = (double)i / (double)ncol[j];
            if (s->circumferential <= 0) {
                double target = G[NS] * (double)i / (double)ncol[j];
                while (seg + 1 < NS && G[seg + 1] < target)
                    seg++;
                double w = G[seg + 1] > G[seg] ? (target - G[seg]) / (G[seg + 1] - G[seg]) : 0;
                q = ((double)seg + w) / NS;
            }
            fin_curve_point_at(annulus, sA[j] + q * LA[j], colA + 3 * c, NULL);
            fin_curve_point_at(free_edge, sF[j] + q * LF[j], colF + 3 * c, NULL);
            col_seg[c] = (int)j;
            col_q[c] = q;
        }
    }
    fin_free(ruling);
    fin_free(cumulative);
    size_t rows = m + 1, np = N * rows;
    xyz = fin_malloc(3 * np * sizeof *xyz);
    ann = fin_calloc(np, sizeof *ann);
    fre = fin_calloc(np, sizeof *fre);
    if (!xyz || !ann || !fre)
        FIN_TRY(fin_error(FIN_ERR_MEMORY, "out of memory lofting"));
    for (size_t r = 0; r < rows; r++) {
        double v = (double)r / (double)m;
        for (c = 0; c < N; c++) {
            size_t p = r * N + c;
            for (int d = 0; d < 3; d++)
                xyz[3 * p + (size_t)d] = (1 - v) * colA[3 * c + (size_t)d] + v * colF[3 * c + (size_t)d];
            ann[p] = r == 0;
            fre[p] = r == m;
        }
    }
    FIN_TRY(fin_mesh_create(&mesh));
    FIN_TRY(fin_mesh_set_points(mesh, np, xyz));
    FIN_TRY(add_patch_cells(mesh, 0, N, rows, 1));
    nq = fin_malloc(np * sizeof *nq);
    nv = fin_malloc(np * sizeof *nv);
    smoothed = fin_malloc(3 * np * sizeof *smoothed);
    if (!nq || !nv || !smoothed)
        FIN_TRY(fin_error(FIN_ERR_MEMORY, "out of memory lofting"));
    for (size_t r = 0; r < rows; r++)
        for (c = 0; c < N; c++) {
            nq[r * N + c] = col_q[c];
            nv[r * N + c] = (double)r / (double)m;
        }
    double jac_before = 0, jac_after = 0;
    int smoothing_used = 0;
    if (s->smoothing_iterations > 0) {
        ruled_surface rs = {annulus, free_edge, sA, sF, LA, LF};
        memcpy(smoothed, xyz, 3 * np * sizeof *xyz);
        double *q_copy = fin_malloc(np * sizeof *q_copy), *v_copy = fin_malloc(np * sizeof *v_copy);
        if (!q_copy || !v_copy) {
            fin_free(q_copy);
            fin_free(v_copy);
            FIN_TRY(fin_error(FIN_ERR_MEMORY, "out of memory lofting"));
        }
        memcpy(q_copy, nq, np * sizeof *nq);
        memcpy(v_copy, nv, np * sizeof *nv);
        smooth_ruled(&rs, N, m, col_seg, col_q, s->smoothing_iterations, smoothed, q_copy, v_copy);
        jac_before = grid_min_jacobian(mesh, xyz);
        jac_after = grid_min_jacobian(mesh, smoothed);
        if (jac_after > jac_before) {
            smoothing_used = 1;
            memcpy(mesh->points, smoothed, 3 * np * sizeof *smoothed);
            memcpy(nq, q_copy, np * sizeof *nq);
            memcpy(nv, v_copy, np * sizeof *nv);
        }
        fin_free(q_copy);
        fin_free(v_copy);
        fin_verbose("loft smoothing: min scaled Jacobian %.4f -> %.4f (%s)", jac_before, jac_after,
                    smoothing_used ? "kept" : "not kept");
    }
    cc = fin_malloc(mesh->n_cells * sizeof *cc);
    if (!cc)
        FIN_TRY(fin_error(FIN_ERR_MEMORY, "out of memory lofting"));
    for (size_t r = 0; r < m; r++)
        for (c = 0; c < N; c++) {
            fin_cell_coordinates *x = &cc[r * N + c];
            size_t j = (size_t)col_seg[c];
            size_t c1 = (c + 1) % N;
            int next_same = (size_t)col_seg[c1] == j && c1 != 0;
            double q = 0.25 * (nq[r * N + c] + nq[(r + 1) * N + c] +
                               (next_same ? nq[r * N + c1] + nq[(r + 1) * N + c1] : 2.0));
            double v = 0.25 * (nv[r * N + c] + nv[(r + 1) * N + c] + nv[r * N + c1] + nv[(r + 1) * N + c1]);
            double ruling_mid = 0.5 * (dist3(colA + 3 * c, colF + 3 * c) + dist3(colA + 3 * c1, colF + 3 * c1));
            x->leaflet = (int)j + 1;
            x->q = q;
            x->v = v;
            x->commissure_distance = (q < 1 - q ? q : 1 - q) * ((1 - v) * LA[j] + v * LF[j]);
            x->free_edge_distance = (1 - v) * ruling_mid;
        }
    double atrium[3] = {s->atrium[0], s->atrium[1], s->atrium[2]};
    if (dot3(atrium, atrium) == 0)
        fin_atrium_direction(annulus, free_edge, atrium);
    FIN_TRY(fin_mesh_orient(mesh, atrium));
    FIN_TRY(fin_tags_apply(mesh, cc, ann, fre, s, 0));
    FIN_TRY(fin_mesh_set_metadata(mesh, "loft", json_pack("{s:s, s:I, s:I, s:I, s:[f,f,f], s:{s:i, s:b, s:f, s:f}}",
                                                          "kind", "valve", "commissures", (json_int_t)k,
                                                          "circumferential", (json_int_t)N,
                                                          "radial", (json_int_t)m, "atrium",
                                                          atrium[0], atrium[1], atrium[2], "smoothing",
                                                          "iterations", s->smoothing_iterations, "kept",
                                                          smoothing_used, "min_scaled_jacobian_before",
                                                          jac_before, "min_scaled_jacobian_after",
                                                          jac_after)));
    *out = mesh;
    mesh = NULL;
cleanup:
    fin_mesh_destroy(&mesh);
    fin_free(ncol);
    fin_free(LA);
    fin_free(colA);
    fin_free(colF);
    fin_free(col_seg);
    fin_free(col_q);
    fin_free(nq);
    fin_free(nv);
    fin_free(smoothed);
    fin_free(xyz);
    fin_free(ann);
    fin_free(fre);
    fin_free(cc);
    return status;
}

int fin_loft_leaflets(const fin_curve *const *annulus, const fin_curve *const *free_edge, size_t n,
                      const fin_loft_settings *s, fin_mesh **out)
{
    int status = FIN_OK;
    fin_mesh *mesh = NULL;
    double *xyz = NULL;
    int *ann = NULL, *fre = NULL;
    fin_cell_coordinates *cc = NULL;
    size_t *cols = NULL, *rowsv = NULL;
    *out = NULL;
    if (n < 1)
        return fin_error(FIN_ERR_INPUT, "no leaflet curves to loft");
    cols = fin_calloc(n, sizeof *cols);
    rowsv = fin_calloc(n, sizeof *rowsv);
    if (!cols || !rowsv)
        FIN_TRY(fin_error(FIN_ERR_MEMORY, "out of memory lofting"));
    size_t np = 0, ncells = 0;
    for (size_t l = 0; l < n; l++) {
        double la = fin_curve_length(annulus[l]), lf = fin_curve_length(free_edge[l]);
        size_t nc = s->circumferential > 0 ? (size_t)s->circumferential
                                           : count_from_size(la > lf ? la : lf, s->element_size, 2);
        double mean = 0;
        for (size_t i = 0; i <= nc; i++) {
            double q = (double)i / (double)nc, pa[3], pf[3];
            fin_curve_point_at(annulus[l], q * la, pa, NULL);
            fin_curve_point_at(free_edge[l], q * lf, pf, NULL);
            mean += dist3(pa, pf) / (double)(nc + 1);
        }
        size_t m = s->radial > 0 ? (size_t)s->radial : count_from_size(mean, s->element_size, 2);
        if (s->radial <= 0 && fabs(mean / s->element_size - (double)m + 1) < 0.5)
            m = m > 2 ? m - 1 : m;
        cols[l] = nc + 1;
        rowsv[l] = m + 1;
        np += (nc + 1) * (m + 1);
        ncells += nc * m;
    }
    xyz = fin_malloc(3 * np * sizeof *xyz);
    ann = fin_calloc(np, sizeof *ann);
    fre = fin_calloc(np, sizeof *fre);
    cc = fin_malloc(ncells * sizeof *cc);
    if (!xyz || !ann || !fre || !cc)
        FIN_TRY(fin_error(FIN_ERR_MEMORY, "out of memory lofting"));
    FIN_TRY(fin_mesh_create(&mesh));
    size_t base = 0, cbase = 0;
    for (size_t l = 0; l < n; l++) {
        size_t nc = cols[l] - 1, m = rowsv[l] - 1;
        double la = fin_curve_length(annulus[l]), lf = fin_curve_length(free_edge[l]);
        double *ruling = fin_malloc(cols[l] * sizeof *ruling);
        if (!ruling)
            FIN_TRY(fin_error(FIN_ERR_MEMORY, "out of memory lofting"));
        for (size_t i = 0; i <= nc; i++) {
            double q = (double)i / (double)nc, pa[3], pf[3];
            fin_curve_point_at(annulus[l], q * la, pa, NULL);
            fin_curve_point_at(free_edge[l], q * lf, pf, NULL);
            ruling[i] = dist3(pa, pf);
            for (size_t r = 0; r <= m; r++) {
                double v = (double)r / (double)m;
                size_t p = base + r * cols[l] + i;
                for (int d = 0; d < 3; d++)
                    xyz[3 * p + (size_t)d] = (1 - v) * pa[d] + v * pf[d];
                ann[p] = r == 0;
                fre[p] = r == m;
            }
        }
        for (size_t r = 0; r < m; r++)
            for (size_t i = 0; i < nc; i++) {
                fin_cell_coordinates *x = &cc[cbase + r * nc + i];
                x->leaflet = (int)l + 1;
                x->q = (i + 0.5) / (double)nc;
                x->v = (r + 0.5) / (double)m;
                x->commissure_distance = HUGE_VAL;
                x->free_edge_distance = (1 - x->v) * 0.5 * (ruling[i] + ruling[i + 1]);
            }
        fin_free(ruling);
        base += cols[l] * rowsv[l];
        cbase += nc * m;
    }
    FIN_TRY(fin_mesh_set_points(mesh, np, xyz));
    base = 0;
    for (size_t l = 0; l < n; l++) {
        FIN_TRY(add_patch_cells(mesh, base, cols[l], rowsv[l], 0));
        base += cols[l] * rowsv[l];
    }
    /* Atrium: away from the free edges, normal to the plane of the annulus chords. */
    double atrium[3] = {s->atrium[0], s->atrium[1], s->atrium[2]};
    if (dot3(atrium, atrium) == 0) {
        /* Mean ruling direction points to the ventricle; remove nothing else. */
        double d[3] = {0, 0, 0};
        for (size_t l = 0; l < n; l++) {
            double ca[3], cf[3];
            fin_curve_centroid(annulus[l], ca);
            fin_curve_centroid(free_edge[l], cf);
            for (int k = 0; k < 3; k++)
                d[k] += cf[k] - ca[k];
        }
        /* The component of the rulings shared by all leaflets (the inward parts cancel). */
        for (int k = 0; k < 3; k++)
            atrium[k] = -d[k];
    }
    FIN_TRY(fin_mesh_orient(mesh, atrium));
    FIN_TRY(fin_tags_apply(mesh, cc, ann, fre, s, 0));
    FIN_TRY(fin_mesh_set_metadata(mesh, "loft", json_pack("{s:s, s:I, s:[f,f,f]}", "kind", "leaflets",
                                                          "leaflets", (json_int_t)n, "atrium",
                                                          atrium[0], atrium[1], atrium[2])));
    *out = mesh;
    mesh = NULL;
cleanup:
    fin_mesh_destroy(&mesh);
    fin_free(xyz);
    fin_free(ann);
    fin_free(fre);
    fin_free(cc);
    fin_free(cols);
    fin_free(rowsv);
    return status;
}

/* Coons patch: p(u,v) from four boundary curves given as sampled arrays:
 * bottom[i] (v=0), top[i] (v=1) for i=0..nu, left[j] (u=0), right[j] (u=1) for j=0..nv. */
static void coons(const double *bottom, const double *top, const double *left, const double *right,
                  size_t nu, size_t nv, size_t i, size_t j, double out[3])
{
    double u = (double)i / (double)nu, v = (double)j / (double)nv;
    for (int d = 0; d < 3; d++) {
        size_t dd = (size_t)d;
        double ruled_u = (1 - v) * bottom[3 * i + dd] + v * top[3 * i + dd];
        double ruled_v = (1 - u) * left[3 * j + dd] + u * right[3 * j + dd];
        double corners = (1 - u) * (1 - v) * bottom[dd] + u * (1 - v) * bottom[3 * nu + dd] +
                         (1 - u) * v * top[dd] + u * v * top[3 * nu + dd];
        out[d] = ruled_u + ruled_v - corners;
    }
}

int fin_loft_disc(const fin_curve *boundary, const fin_loft_settings *s, fin_mesh **out)
{
    int status = FIN_OK;
    fin_mesh *mesh = NULL;
    double *outer = NULL, *inner = NULL, *xyz = NULL, *edge_a = NULL, *edge_b = NULL;
    int64_t *id_inner = NULL, *id_ring = NULL;
    int *ann = NULL, *fre = NULL;
    fin_cell_coordinates *cc = NULL;
    *out = NULL;
    if (!fin_curve_closed(boundary))
        return fin_error(FIN_ERR_INPUT, "the disc boundary must be a closed curve");
    const double alpha = 0.6, beta = 0.35; /* central block scale and edge bulge */
    double L = fin_curve_length(boundary), centre[3];
    fin_curve_centroid(boundary, centre);
    size_t nq = s->circumferential > 0 ? (size_t)s->circumferential
                                       : count_from_size(0.25 * L, s->element_size, 2);
    size_t nb = 4 * nq;
    outer = fin_malloc(3 * nb * sizeof *outer);
    inner = fin_malloc(3 * nb * sizeof *inner);
    if (!outer || !inner)
        FIN_TRY(fin_error(FIN_ERR_MEMORY, "out of memory meshing the disc"));
    double mean_radius = 0;
    for (size_t i = 0; i < nb; i++) {
        fin_curve_point_at(boundary, L * (double)i / (double)nb, outer + 3 * i, NULL);
        mean_radius += dist3(outer + 3 * i, centre) / (double)nb;
    }
    /* Central-block boundary: corners at the quarter points scaled by alpha; edges blend
     * the straight chord with the scaled boundary. */
    for (size_t qd = 0; qd < 4; qd++) {
        const double *b0 = outer + 3 * (qd * nq), *b1 = outer + 3 * (((qd + 1) % 4) * nq);
        for (size_t i = 0; i < nq; i++) {
            double t = (double)i / (double)nq;
            const double *b = outer + 3 * (qd * nq + i);
            for (int d = 0; d < 3; d++) {
                double c0 = centre[d] + alpha * (b0[d] - centre[d]);
                double c1 = centre[d] + alpha * (b1[d] - centre[d]);
                double line = (1 - t) * c0 + t * c1;
                double curved = centre[d] + alpha * (b[d] - centre[d]);
                inner[3 * (qd * nq + i) + (size_t)d] = (1 - beta) * line + beta * curved;
            }
        }
    }
    double ring_width = (1 - alpha) * mean_radius;
    double inner_size = alpha * L / (double)nb, outer_size = L / (double)nb;
    size_t m = s->radial > 0 ? (size_t)s->radial
                             : count_from_size(ring_width / (0.5 * (inner_size + outer_size)) - 0.5, 1.0, 1);
    /* Node numbering: central block (nq+1)^2 grid, then ring layers 1..m of nb nodes each
     * (layer 0 of the ring is the central block's boundary). */
    size_t n_inner = (nq + 1) * (nq + 1), np = n_inner + m * nb;
    xyz = fin_malloc(3 * np * sizeof *xyz);
    id_inner = fin_malloc(n_inner * sizeof *id_inner);
    id_ring = fin_malloc((m + 1) * nb * sizeof *id_ring);
    edge_a = fin_malloc(3 * (nq + 1) * 4 * sizeof *edge_a);
    edge_b = fin_malloc(3 * (m + 1) * 2 * sizeof *edge_b);
    ann = fin_calloc(np, sizeof *ann);
    fre = fin_calloc(np, sizeof *fre);
    if (!xyz || !id_inner || !id_ring || !edge_a || !edge_b || !ann || !fre)
        FIN_TRY(fin_error(FIN_ERR_MEMORY, "out of memory meshing the disc"));
    /* Central block edges: bottom = quarter 0 (corner 0 -> 1), right = quarter 1
     * (corner 1 -> 2), top = quarter 2 reversed (corner 3 -> 2), left = quarter 3 reversed. */
    double *bottom = edge_a, *right = edge_a + 3 * (nq + 1), *top = edge_a + 6 * (nq + 1),
           *left = edge_a + 9 * (nq + 1);
    for (size_t i = 0; i <= nq; i++)
        for (int d = 0; d < 3; d++) {
            size_t dd = (size_t)d;
            bottom[3 * i + dd] = inner[3 * ((0 * nq + i) % nb) + dd];
            right[3 * i + dd] = inner[3 * ((1 * nq + i) % nb) + dd];
            top[3 * i + dd] = inner[3 * ((3 * nq - i) % nb) + dd];
            left[3 * i + dd] = inner[3 * ((4 * nq - i) % nb) + dd];
        }
    /* Ring index of inner-boundary node b (0..nb-1) in the central grid (i, j). */
    size_t p = 0;
    for (size_t j = 0; j <= nq; j++)
        for (size_t i = 0; i <= nq; i++, p++) {
            coons(bottom, top, left, right, nq, nq, i, j, xyz + 3 * p);
            id_inner[j * (nq + 1) + i] = (int64_t)p;
        }
    for (size_t b = 0; b < nb; b++) {
        size_t qd = b / nq, t = b % nq, i = 0, j = 0;
        switch (qd) {
        case 0: i = t; j = 0; break;
        case 1: i = nq; j = t; break;
        case 2: i = nq - t; j = nq; break;
        default: i = 0; j = nq - t; break;
        }
        id_ring[b] = id_inner[j * (nq + 1) + i];
    }
    /* Ring blocks: Coons patch per quarter between the inner edge and the boundary arc. */
    for (size_t qd = 0; qd < 4; qd++) {
        double *lft = edge_b, *rgt = edge_b + 3 * (m + 1);
        const double *i0 = inner + 3 * (qd * nq), *i1 = inner + 3 * (((qd + 1) % 4) * nq);
        const double *o0 = outer + 3 * (qd * nq), *o1 = outer + 3 * (((qd + 1) % 4) * nq);
        for (size_t r = 0; r <= m; r++) {
            double v = (double)r / (double)m;
            for (int d = 0; d < 3; d++) {
                lft[3 * r + (size_t)d] = (1 - v) * i0[d] + v * o0[d];
                rgt[3 * r + (size_t)d] = (1 - v) * i1[d] + v * o1[d];
            }
        }
        double *bot = fin_malloc(3 * (nq + 1) * sizeof *bot), *tp = fin_malloc(3 * (nq + 1) * sizeof *tp);
        if (!bot || !tp) {
            fin_free(bot);
            fin_free(tp);
            FIN_TRY(fin_error(FIN_ERR_MEMORY, "out of memory meshing the disc"));
        }
        for (size_t i = 0; i <= nq; i++)
            for (int d = 0; d < 3; d++) {
                bot[3 * i + (size_t)d] = inner[3 * ((qd * nq + i) % nb) + (size_t)d];
                tp[3 * i + (size_t)d] = outer[3 * ((qd * nq + i) % nb) + (size_t)d];
            }
        for (size_t r = 1; r <= m; r++)
            for (size_t i = 0; i < nq; i++) {
                size_t b = qd * nq + i, pid = n_inner + (r - 1) * nb + b;
                coons(bot, tp, lft, rgt, nq, m, i, r, xyz + 3 * pid);
                id_ring[r * nb + b] = (int64_t)pid;
                ann[pid] = r == m;
            }
        fin_free(bot);
        fin_free(tp);
    }
    /* Exact boundary points (Coons reproduces them; copy to avoid round-off). */
    for (size_t b = 0; b < nb; b++)
        memcpy(xyz + 3 * (n_inner + (m - 1) * nb + b), outer + 3 * b, 3 * sizeof *xyz);
    FIN_TRY(fin_mesh_create(&mesh));
    FIN_TRY(fin_mesh_set_points(mesh, np, xyz));
    for (size_t j = 0; j < nq; j++)
        for (size_t i = 0; i < nq; i++) {
            int64_t ids[4] = {id_inner[j * (nq + 1) + i], id_inner[j * (nq + 1) + i + 1],
                              id_inner[(j + 1) * (nq + 1) + i + 1], id_inner[(j + 1) * (nq + 1) + i]};
            FIN_TRY(fin_mesh_add_cell(mesh, FIN_CELL_QUAD, 4, ids));
        }
    for (size_t r = 0; r < m; r++)
        for (size_t b = 0; b < nb; b++) {
            size_t b1 = (b + 1) % nb;
            int64_t ids[4] = {id_ring[r * nb + b], id_ring[r * nb + b1], id_ring[(r + 1) * nb + b1],
                              id_ring[(r + 1) * nb + b]};
            FIN_TRY(fin_mesh_add_cell(mesh, FIN_CELL_QUAD, 4, ids));
        }
    cc = fin_malloc(mesh->n_cells * sizeof *cc);
    if (!cc)
        FIN_TRY(fin_error(FIN_ERR_MEMORY, "out of memory meshing the disc"));
    for (size_t c = 0; c < mesh->n_cells; c++) {
        double x[3];
        fin_cell_centroid(mesh, c, x);
        cc[c].leaflet = 1;
        cc[c].q = 0.5;
        cc[c].v = dist3(x, centre) / mean_radius;
        cc[c].commissure_distance = HUGE_VAL;
        cc[c].free_edge_distance = HUGE_VAL;
    }
    double atrium[3] = {s->atrium[0], s->atrium[1], s->atrium[2]};
    if (dot3(atrium, atrium) == 0)
        fin_atrium_direction(boundary, NULL, atrium);
    FIN_TRY(fin_mesh_orient(mesh, atrium));
    FIN_TRY(fin_tags_apply(mesh, cc, ann, fre, s, 1));
    FIN_TRY(fin_mesh_set_metadata(mesh, "loft", json_pack("{s:s, s:I, s:I, s:f, s:f, s:[f,f,f]}", "kind",
                                                          "disc", "per_quarter", (json_int_t)nq,
                                                          "ring_layers", (json_int_t)m, "alpha", alpha,
                                                          "beta", beta, "atrium", atrium[0],
                                                          atrium[1], atrium[2])));
    *out = mesh;
    mesh = NULL;
cleanup:
    fin_mesh_destroy(&mesh);
    fin_free(outer);
    fin_free(inner);
    fin_free(xyz);
    fin_free(edge_a);
    fin_free(edge_b);
    fin_free(id_inner);
    fin_free(id_ring);
    fin_free(ann);
    fin_free(fre);
    fin_free(cc);
    return status;
}

/* ------------------------------------------------------------------------ */
/* import                                                                   */

/* Commissure-normalised position: segment index + fraction, in [0, k). */
static double theta_of(const fin_curve *curve, const double *sc, size_t k, double s, double *seg_len)
{
    if (k == 0) {
        *seg_len = fin_curve_length(curve);
        return fin_curve_closed(curve) ? s / fin_curve_length(curve) : s / fin_curve_length(curve);
    }
    for (size_t j = 0; j < k; j++) {
        double len = k == 1 ? fin_curve_length(curve) : fin_curve_forward_distance(curve, sc[j], sc[(j + 1) % k]);
        double d = fin_curve_forward_distance(curve, sc[j], s);
        if (d < len || j == k - 1) {
            *seg_len = len;
            double f = len > 0 ? d / len : 0;
            if (f >= 1)
                f = 1 - 1e-12;
            return (double)j + f;
        }
    }
    *seg_len = fin_curve_length(curve);
    return 0;
}

int fin_tags_import(fin_mesh *mesh, const fin_curve *annulus, const fin_curve *free_edge,
                    const double *sA, const double *sF, size_t k, double tolerance,
                    const fin_loft_settings *s)
{
    int status = FIN_OK;
    fin_edge *edges = NULL;
    size_t n_edges = 0;
    int *boundary = NULL, *ann = NULL, *fre = NULL;
    int64_t *fe_nodes = NULL;
    fin_cell_coordinates *cc = NULL;
    boundary = fin_calloc(mesh->n_points + 1, sizeof *boundary);
    ann = fin_calloc(mesh->n_points + 1, sizeof *ann);
    fre = fin_calloc(mesh->n_points + 1, sizeof *fre);
    cc = fin_malloc((mesh->n_cells + 1) * sizeof *cc);
    fe_nodes = fin_malloc((mesh->n_points + 1) * sizeof *fe_nodes);
    if (!boundary || !ann || !fre || !cc || !fe_nodes)
        FIN_TRY(fin_error(FIN_ERR_MEMORY, "out of memory tagging the mesh"));
    FIN_TRY(fin_mesh_edges(mesh, &edges, &n_edges, NULL));
    for (size_t e = 0; e < n_edges; e++)
        if (edges[e].cell[1] < 0)
            boundary[edges[e].a] = boundary[edges[e].b] = 1;
    size_t n_ann = 0, n_fe = 0;
    for (size_t i = 0; i < mesh->n_points; i++) {
        if (!boundary[i])
            continue;
        double d = 0;
        fin_curve_project(annulus, mesh->points + 3 * i, NULL, &d, NULL);
        if (d <= tolerance) {
            ann[i] = 1;
            n_ann++;
        } else {
            fre[i] = 1;
            fe_nodes[n_fe++] = (int64_t)i;
        }
    }
    if (n_ann == 0)
        FIN_TRY(fin_error(FIN_ERR_INPUT,
                          "no boundary node of the mesh is within %.3f mm of the annulus curve", tolerance));
    double kk = (double)(k ? k : 1);
    for (size_t c = 0; c < mesh->n_cells; c++) {
        double x[3], s_a = 0, d_a = 0, len_a = 0, len_f = 0;
        fin_cell_centroid(mesh, c, x);
        fin_curve_project(annulus, x, &s_a, &d_a, NULL);
        double th_a = theta_of(annulus, sA, k, s_a, &len_a), th = th_a, d_f = HUGE_VAL;
        len_f = len_a;
        if (free_edge) {
            double s_f = 0;
            fin_curve_project(free_edge, x, &s_f, &d_f, NULL);
            if (sF) {
                double th_f = theta_of(free_edge, sF, k, s_f, &len_f);
                double diff = th_f - th_a;
                if (fin_curve_closed(annulus)) {
                    diff = fmod(diff + 1.5 * kk, kk) - 0.5 * kk;
                }
                double w = d_a + d_f > 0 ? d_a / (d_a + d_f) : 0;
                th = th_a + w * diff;
                if (fin_curve_closed(annulus))
                    th = fmod(th + kk, kk);
            }
        } else {
            for (size_t i = 0; i < n_fe; i++) {
                const double *p = mesh->points + 3 * fe_nodes[i];
                double d = dist3(p, x);
                if (d < d_f)
                    d_f = d;
            }
        }
        double w = (isfinite(d_f) && d_a + d_f > 0) ? d_a / (d_a + d_f) : 0;
        size_t seg = (size_t)floor(th);
        if (seg >= (size_t)kk)
            seg = (size_t)kk - 1;
        double q = th - (double)seg;
        cc[c].leaflet = (int)seg + 1;
        cc[c].q = q;
        cc[c].v = w;
        cc[c].commissure_distance =
            k ? (q < 1 - q ? q : 1 - q) * ((1 - w) * len_a + w * len_f) : HUGE_VAL;
        cc[c].free_edge_distance = d_f;
    }
    double atrium[3] = {s->atrium[0], s->atrium[1], s->atrium[2]};
    if (dot3(atrium, atrium) == 0)
        fin_atrium_direction(annulus, free_edge, atrium);
    FIN_TRY(fin_mesh_orient(mesh, atrium));
    FIN_TRY(fin_tags_apply(mesh, cc, ann, fre, s, 0));
    FIN_TRY(fin_mesh_set_metadata(mesh, "import_tags", json_pack("{s:I, s:I, s:f}", "annulus_nodes",
                                                                 (json_int_t)n_ann, "free_edge_nodes",
                                                                 (json_int_t)n_fe, "tolerance_mm",
                                                                 tolerance)));
cleanup:
    fin_free(edges);
    fin_free(boundary);
    fin_free(ann);
    fin_free(fre);
    fin_free(cc);
    fin_free(fe_nodes);
    return status;
}
