/* bvh.c: triangle BVH and point kd-tree (see bvh.h).
 *
 * Both trees share one builder: items (triangles or points) are represented
 * by their centroids; a node covering more than LEAF_SIZE items splits them
 * at the median centroid along the longest axis of the centroid bounds
 * (quickselect, ties broken by item index so that the tree is the same on
 * every run).  Nodes are stored in pre-order: an interior node's left child
 * follows it, the right child's index is stored.  Boxes are computed after
 * the build and on every refit, children before parents (reverse pre-order),
 * and padded by 1e-9 of the box extent plus 1e-12 of the coordinate
 * magnitude so that rounding never lets a closest point or ray hit fall
 * outside the box of its triangle.
 *
 * Queries walk the tree with an explicit stack, nearer child first, and skip
 * a node when the lower bound it gives (squared box distance; ray parameter
 * interval of the box) cannot beat the best found so far within a relative
 * slack of 1e-10.  Leaves run the same kernels a brute-force loop would, so
 * results are identical to brute force (bvh.h).
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#include "bvh.h"

#include "geom.h"
#include "log.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define LEAF_SIZE 8 /* items per leaf */
#define STACK_SIZE 128 /* depth <= log2(2^32) + slack; the median split halves each level */
#define PRUNE_SLACK 1e-10

typedef struct tree_node {
    double lo[3], hi[3];
    uint32_t first; /* leaf: first item position; interior: index of the right child */
    uint32_t count; /* leaf: item count (> 0); interior: 0 */
} tree_node;

typedef struct tree {
    size_t n_items;
    size_t n_nodes;
    tree_node *nodes;
    uint32_t *order; /* item index at each tree position */
} tree;

struct fin_bvh {
    size_t n_points;
    const double *points;
    tree t;
    int64_t *triangles; /* 3 ids per triangle, in the caller's order */
    double *coords;     /* 9 coordinates per triangle, in tree order */
};

struct fin_point_tree {
    tree t;
    double *xyz; /* 3 coordinates per point, in tree order */
    int64_t *ids; /* original index per tree position */
};

/* --- builder ----------------------------------------------------------------- */

typedef struct build_context {
    double *keys;    /* 3 centroid coordinates per tree position, permuted with order */
    uint32_t *order;
    tree_node *nodes;
    size_t n_nodes;
    int axis;
} build_context;

static inline int position_less(const build_context *b, size_t i, size_t j)
{
    double ki = b->keys[3 * i + (size_t)b->axis], kj = b->keys[3 * j + (size_t)b->axis];
    return ki < kj || (ki == kj && b->order[i] < b->order[j]);
}

static inline void position_swap(build_context *b, size_t i, size_t j)
{
    uint32_t t = b->order[i];
    b->order[i] = b->order[j];
    b->order[j] = t;
    double k[3];
    memcpy(k, b->keys + 3 * i, sizeof k);
    memcpy(b->keys + 3 * i, b->keys + 3 * j, sizeof k);
    memcpy(b->keys + 3 * j, k, sizeof k);
}

/* Partially order positions [lo, hi) so that position k holds the k-th item (quickselect). */
static void select_kth(build_context *b, size_t lo, size_t hi, size_t k)
{
    while (hi - lo > 1) {
        size_t mid = lo + (hi - lo) / 2;
        /* median of three as pivot, moved to hi-1 */
        if (position_less(b, mid, lo))
            position_swap(b, mid, lo);
        if (position_less(b, hi - 1, lo))
            position_swap(b, hi - 1, lo);
        if (position_less(b, mid, hi - 1))
            position_swap(b, mid, hi - 1);
        size_t store = lo;
        for (size_t i = lo; i + 1 < hi; i++)
            if (position_less(b, i, hi - 1)) {
                position_swap(b, i, store);
                store++;
            }
        position_swap(b, hi - 1, store);
        if (store == k)
            return;
        if (k < store)
            hi = store;
        else
            lo = store + 1;
    }
}

static void build_node(build_context *b, size_t first, size_t count)
{
    size_t index = b->n_nodes++;
    tree_node *node = &b->nodes[index];
    if (count <= LEAF_SIZE) {
        node->first = (uint32_t)first;
        node->count = (uint32_t)count;
        return;
    }
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (size_t i = first; i < first + count; i++)
        for (int k = 0; k < 3; k++) {
            double c = b->keys[3 * i + (size_t)k];
            lo[k] = c < lo[k] ? c : lo[k];
            hi[k] = c > hi[k] ? c : hi[k];
        }
    int axis = 0;
    for (int k = 1; k < 3; k++)
        if (hi[k] - lo[k] > hi[axis] - lo[axis])
            axis = k;
    b->axis = axis;
    size_t half = count / 2;
    select_kth(b, first, first + count, first + half);
    build_node(b, first, half);
    b->nodes[index].count = 0;
    b->nodes[index].first = (uint32_t)b->n_nodes;
    build_node(b, first + half, count - half);
}

/* Build over @p centroids (3 per item), which are permuted into tree order. */
static int tree_build(tree *t, size_t n_items, double *centroids)
{
    memset(t, 0, sizeof *t);
    t->n_items = n_items;
    if (n_items == 0)
        return FIN_OK;
    if (n_items >= UINT32_MAX / 2)
        return fin_error(FIN_ERR_INPUT, "spatial tree: %zu items is too many", n_items);
    t->order = fin_malloc(n_items * sizeof *t->order);
    t->nodes = fin_calloc(2 * n_items, sizeof *t->nodes);
    if (!t->order || !t->nodes) {
        fin_free(t->order);
        fin_free(t->nodes);
        memset(t, 0, sizeof *t);
        return fin_error(FIN_ERR_MEMORY, "out of memory building a tree of %zu items", n_items);
    }
    for (size_t i = 0; i < n_items; i++)
        t->order[i] = (uint32_t)i;
    build_context b = {centroids, t->order, t->nodes, 0, 0};
    build_node(&b, 0, n_items);
    t->n_nodes = b.n_nodes;
    return FIN_OK;
}

static void tree_free(tree *t)
{
    fin_free(t->order);
    fin_free(t->nodes);
    memset(t, 0, sizeof *t);
}

static void pad_box(tree_node *node)
{
    double extent = 0, magnitude = 0;
    for (int k = 0; k < 3; k++) {
        double e = node->hi[k] - node->lo[k];
        extent = e > extent ? e : extent;
        double m = fmax(fabs(node->lo[k]), fabs(node->hi[k]));
        magnitude = m > magnitude ? m : magnitude;
    }
    double pad = 1e-9 * extent + 1e-12 * magnitude + 1e-300;
    for (int k = 0; k < 3; k++) {
        node->lo[k] -= pad;
        node->hi[k] += pad;
    }
}

/* Boxes from item coordinates: item at tree position i has @p stride/3 points at coords + stride*i. */
static void tree_refit(tree *t, const double *coords, int stride)
{
    for (size_t n = t->n_nodes; n-- > 0;) {
        tree_node *node = &t->nodes[n];
        for (int k = 0; k < 3; k++) {
            node->lo[k] = INFINITY;
            node->hi[k] = -INFINITY;
        }
        if (node->count > 0) {
            for (size_t i = node->first; i < (size_t)node->first + node->count; i++)
                for (int v = 0; v < stride; v += 3)
                    for (int k = 0; k < 3; k++) {
                        double c = coords[(size_t)stride * i + (size_t)v + (size_t)k];
                        node->lo[k] = c < node->lo[k] ? c : node->lo[k];
                        node->hi[k] = c > node->hi[k] ? c : node->hi[k];
                    }
            pad_box(node);
        } else {
            const tree_node *l = &t->nodes[n + 1], *r = &t->nodes[node->first];
            for (int k = 0; k < 3; k++) {
                node->lo[k] = fmin(l->lo[k], r->lo[k]);
                node->hi[k] = fmax(l->hi[k], r->hi[k]);
            }
        }
    }
}

static double box_distance2(const tree_node *node, const double *p)
{
    double d2 = 0;
    for (int k = 0; k < 3; k++) {
        double d = 0;
        if (p[k] < node->lo[k])
            d = node->lo[k] - p[k];
        else if (p[k] > node->hi[k])
            d = p[k] - node->hi[k];
        d2 += d * d;
    }
    return d2;
}

/*
 * Nearest-search step at inner @p node: push its children that lie within
 * squared distance @p limit2 of @p p, the nearer one last (popped first).
 */
static void push_children(const tree_node *nodes, const tree_node *node, const double *p, double limit2,
                          uint32_t *stack, int *top)
{
    uint32_t left = (uint32_t)(node - nodes) + 1, right = node->first;
    double dl = box_distance2(&nodes[left], p), dr = box_distance2(&nodes[right], p);
    uint32_t near = dl <= dr ? left : right, far = dl <= dr ? right : left;
    double dfar = dl <= dr ? dr : dl, dnear = dl <= dr ? dl : dr;
    if (dfar <= limit2 && *top < STACK_SIZE)
        stack[(*top)++] = far;
    if (dnear <= limit2 && *top < STACK_SIZE)
        stack[(*top)++] = near;
}

/* --- triangle BVH ------------------------------------------------------------ */

static void bvh_gather(fin_bvh *bvh)
{
    for (size_t i = 0; i < bvh->t.n_items; i++) {
        const int64_t *tri = bvh->triangles + 3 * (size_t)bvh->t.order[i];
        for (int v = 0; v < 3; v++)
            memcpy(bvh->coords + 9 * i + 3 * v, bvh->points + 3 * tri[v], 3 * sizeof(double));
    }
}

int fin_bvh_create(size_t n_points, const double *points, size_t n_triangles,
                   const int64_t *triangles, fin_bvh **out)
{
    int status = FIN_OK;
    double *centroids = NULL;
    fin_bvh *bvh = fin_calloc(1, sizeof *bvh);
    if (!bvh)
        return fin_error(FIN_ERR_MEMORY, "out of memory creating a BVH");
    bvh->n_points = n_points;
    bvh->points = points;
    for (size_t i = 0; i < 3 * n_triangles; i++)
        if (triangles[i] < 0 || (uint64_t)triangles[i] >= n_points) {
            status = fin_error(FIN_ERR_INPUT, "BVH: triangle %zu: point id %lld out of range [0, %zu)",
                               i / 3, (long long)triangles[i], n_points);
            goto cleanup;
        }
    for (size_t i = 0; i < 3 * n_points; i++)
        if (!isfinite(points[i])) {
            status = fin_error(FIN_ERR_INPUT, "BVH: point %zu: coordinate is not finite", i / 3);
            goto cleanup;
        }
    if (n_triangles > 0) {
        bvh->triangles = fin_malloc(3 * n_triangles * sizeof *bvh->triangles);
        bvh->coords = fin_malloc(9 * n_triangles * sizeof *bvh->coords);
        centroids = fin_malloc(3 * n_triangles * sizeof *centroids);
        if (!bvh->triangles || !bvh->coords || !centroids) {
            status = fin_error(FIN_ERR_MEMORY, "out of memory creating a BVH of %zu triangles",
                               n_triangles);
            goto cleanup;
        }
        memcpy(bvh->triangles, triangles, 3 * n_triangles * sizeof *triangles);
        for (size_t i = 0; i < n_triangles; i++)
            fin_geom_triangle_centroid(points + 3 * triangles[3 * i], points + 3 * triangles[3 * i + 1],
                                       points + 3 * triangles[3 * i + 2], centroids + 3 * i);
    }
    FIN_TRY(tree_build(&bvh->t, n_triangles, centroids));
    bvh_gather(bvh);
    tree_refit(&bvh->t, bvh->coords, 9);
    *out = bvh;
    bvh = NULL;
cleanup:
    fin_free(centroids);
    fin_bvh_destroy(&bvh);
    return status;
}

void fin_bvh_destroy(fin_bvh **bvh)
{
    if (!bvh || !*bvh)
        return;
    tree_free(&(*bvh)->t);
    fin_free((*bvh)->triangles);
    fin_free((*bvh)->coords);
    fin_free(*bvh);
    *bvh = NULL;
}

int fin_bvh_refit(fin_bvh *bvh, const double *points)
{
    for (size_t i = 0; i < 3 * bvh->n_points; i++)
        if (!isfinite(points[i]))
            return fin_error(FIN_ERR_NUMERIC, "BVH refit: point %zu: coordinate is not finite", i / 3);
    bvh->points = points;
    bvh_gather(bvh);
    tree_refit(&bvh->t, bvh->coords, 9);
    return FIN_OK;
}

size_t fin_bvh_triangle_count(const fin_bvh *bvh)
{
    return bvh->t.n_items;
}

int fin_bvh_nearest_point(const fin_bvh *bvh, const double *p, double max_distance,
                          fin_bvh_nearest *out)
{
    out->triangle = -1;
    out->distance2 = INFINITY;
    if (bvh->t.n_items == 0 || !(max_distance >= 0))
        return 0;
    double best2 = max_distance * max_distance;
    int64_t best = INT64_MAX;
    double best_point[3] = {0, 0, 0}, best_bary[3] = {0, 0, 0};
    uint32_t stack[STACK_SIZE];
    int top = 0;
    const tree_node *nodes = bvh->t.nodes;
    if (box_distance2(&nodes[0], p) <= best2 * (1 + PRUNE_SLACK))
        stack[top++] = 0;
    while (top > 0) {
        const tree_node *node = &nodes[stack[--top]];
        if (box_distance2(node, p) > best2 * (1 + PRUNE_SLACK))
            continue;
        if (node->count > 0) {
            for (size_t i = node->first; i < (size_t)node->first + node->count; i++) {
                const double *c = bvh->coords + 9 * i;
                double q[3], w[3];
                double d2 = fin_geom_closest_point_triangle(p, c, c + 3, c + 6, q, w);
                int64_t id = (int64_t)bvh->t.order[i];
                if (d2 < best2 || (d2 == best2 && id < best)) {
                    best2 = d2;
                    best = id;
                    memcpy(best_point, q, sizeof q);
                    memcpy(best_bary, w, sizeof w);
                }
            }
            continue;
        }
        push_children(nodes, node, p, best2 * (1 + PRUNE_SLACK), stack, &top);
    }
    if (best == INT64_MAX)
        return 0;
    out->triangle = best;
    out->distance2 = best2;
    memcpy(out->point, best_point, sizeof best_point);
    memcpy(out->bary, best_bary, sizeof best_bary);
    return 1;
}

static int compare_id(const void *a, const void *b)
{
    int64_t x = *(const int64_t *)a, y = *(const int64_t *)b;
    return (x > y) - (x < y);
}

size_t fin_bvh_within(const fin_bvh *bvh, const double *p, double radius, int64_t *ids, size_t capacity)
{
    if (bvh->t.n_items == 0 || !(radius >= 0))
        return 0;
    double r2 = radius * radius;
    size_t found = 0;
    uint32_t stack[STACK_SIZE];
    int top = 0;
    stack[top++] = 0;
    const tree_node *nodes = bvh->t.nodes;
    while (top > 0) {
        const tree_node *node = &nodes[stack[--top]];
        if (box_distance2(node, p) > r2 * (1 + PRUNE_SLACK))
            continue;
        if (node->count == 0) {
            if (top + 2 <= STACK_SIZE) {
                stack[top++] = node->first;
                stack[top++] = (uint32_t)(node - nodes) + 1;
            }
            continue;
        }
        for (size_t i = node->first; i < (size_t)node->first + node->count; i++) {
            const double *c = bvh->coords + 9 * i;
            if (fin_geom_closest_point_triangle(p, c, c + 3, c + 6, NULL, NULL) <= r2) {
                if (found < capacity)
                    ids[found] = (int64_t)bvh->t.order[i];
                found++;
            }
        }
    }
    if (ids && capacity > 0)
        qsort(ids, found < capacity ? found : capacity, sizeof *ids, compare_id);
    return found;
}

/* Parameter interval [*t0, *t1] of the line inside the box; 0 if it misses. */
static int box_ray(const tree_node *node, const double *o, const double *d, double *t0, double *t1)
{
    double lo = -INFINITY, hi = INFINITY;
    for (int k = 0; k < 3; k++) {
        if (d[k] == 0) {
            if (o[k] < node->lo[k] || o[k] > node->hi[k])
                return 0;
            continue;
        }
        double a = (node->lo[k] - o[k]) / d[k], b = (node->hi[k] - o[k]) / d[k];
        if (a > b) {
            double t = a; a = b; b = t;
        }
        lo = a > lo ? a : lo;
        hi = b < hi ? b : hi;
    }
    *t0 = lo;
    *t1 = hi;
    return lo <= hi;
}

int fin_bvh_ray(const fin_bvh *bvh, const double *origin, const double *dir, double max_distance,
                fin_bvh_hit *forward, fin_bvh_hit *backward)
{
    if (forward)
        forward->triangle = -1;
    if (backward)
        backward->triangle = -1;
    double length = fin_geom_norm(dir);
    if (bvh->t.n_items == 0 || !(length > 0) || !(max_distance >= 0) || (!forward && !backward))
        return 0;
    double tmax = max_distance / length;
    /* best ray parameters so far; a box is useful if its interval meets [t_back, t_front] */
    double t_front = forward ? tmax : 0, t_back = backward ? -tmax : 0;
    int64_t best_front = INT64_MAX, best_back = INT64_MAX;
    fin_geom_hit hit_front = {0, 0, 0, 0}, hit_back = {0, 0, 0, 0};
    uint32_t stack[STACK_SIZE];
    int top = 0;
    stack[top++] = 0;
    const tree_node *nodes = bvh->t.nodes;
    while (top > 0) {
        const tree_node *node = &nodes[stack[--top]];
        double t0, t1;
        if (!box_ray(node, origin, dir, &t0, &t1))
            continue;
        double slack_front = PRUNE_SLACK * fabs(t_front) + 1e-300;
        double slack_back = PRUNE_SLACK * fabs(t_back) + 1e-300;
        if (t1 < t_back - slack_back || t0 > t_front + slack_front)
            continue;
        if (node->count == 0) {
            if (top + 2 <= STACK_SIZE) {
                stack[top++] = node->first;
                stack[top++] = (uint32_t)(node - nodes) + 1;
            }
            continue;
        }
        for (size_t i = node->first; i < (size_t)node->first + node->count; i++) {
            const double *c = bvh->coords + 9 * i;
            fin_geom_hit h;
            if (!fin_geom_ray_triangle(origin, dir, c, c + 3, c + 6, &h))
                continue;
            if (!(fabs(h.t) * length <= max_distance))
                continue;
            int64_t id = (int64_t)bvh->t.order[i];
            if (h.t >= 0) {
                if (forward && (h.t < t_front || (h.t == t_front && id < best_front))) {
                    t_front = h.t;
                    best_front = id;
                    hit_front = h;
                }
            } else if (backward && (h.t > t_back || (h.t == t_back && id < best_back))) {
                t_back = h.t;
                best_back = id;
                hit_back = h;
            }
        }
    }
    int found = 0;
    const fin_geom_hit *hits[2] = {&hit_front, &hit_back};
    int64_t ids[2] = {best_front, best_back};
    fin_bvh_hit *outs[2] = {forward, backward};
    for (int s = 0; s < 2; s++) {
        if (!outs[s] || ids[s] == INT64_MAX)
            continue;
        const fin_geom_hit *h = hits[s];
        const int64_t *tri = bvh->triangles + 3 * ids[s];
        outs[s]->triangle = ids[s];
        outs[s]->t = h->t;
        outs[s]->bary[0] = h->u;
        outs[s]->bary[1] = h->v;
        outs[s]->bary[2] = h->w;
        for (int k = 0; k < 3; k++)
            outs[s]->point[k] = h->u * bvh->points[3 * tri[0] + k] + h->v * bvh->points[3 * tri[1] + k] +
                                h->w * bvh->points[3 * tri[2] + k];
        found++;
    }
    return found;
}

/* --- point kd-tree ------------------------------------------------------------ */

int fin_point_tree_create(size_t n, const double *points, const unsigned char *use,
                          fin_point_tree **out)
{
    int status = FIN_OK;
    double *selected = NULL;
    int64_t *ids = NULL;
    fin_point_tree *tree_ = fin_calloc(1, sizeof *tree_);
    if (!tree_)
        return fin_error(FIN_ERR_MEMORY, "out of memory creating a point tree");
    size_t count = 0;
    for (size_t i = 0; i < n; i++) {
        if (use && !use[i])
            continue;
        if (!isfinite(points[3 * i]) || !isfinite(points[3 * i + 1]) || !isfinite(points[3 * i + 2])) {
            status = fin_error(FIN_ERR_INPUT, "point tree: point %zu: coordinate is not finite", i);
            goto cleanup;
        }
        count++;
    }
    if (count > 0) {
        selected = fin_malloc(3 * count * sizeof *selected);
        ids = fin_malloc(count * sizeof *ids);
        tree_->xyz = fin_malloc(3 * count * sizeof *tree_->xyz);
        tree_->ids = fin_malloc(count * sizeof *tree_->ids);
        if (!selected || !ids || !tree_->xyz || !tree_->ids) {
            status = fin_error(FIN_ERR_MEMORY, "out of memory creating a point tree of %zu points", count);
            goto cleanup;
        }
        size_t j = 0;
        for (size_t i = 0; i < n; i++)
            if (!use || use[i]) {
                memcpy(selected + 3 * j, points + 3 * i, 3 * sizeof(double));
                ids[j++] = (int64_t)i;
            }
    }
    FIN_TRY(tree_build(&tree_->t, count, selected));
    for (size_t i = 0; i < count; i++) {
        /* the build permuted the coordinates into tree order; order[i] is the selected index */
        memcpy(tree_->xyz + 3 * i, selected + 3 * i, 3 * sizeof(double));
        tree_->ids[i] = ids[tree_->t.order[i]];
    }
    tree_refit(&tree_->t, tree_->xyz, 3);
    *out = tree_;
    tree_ = NULL;
cleanup:
    fin_free(selected);
    fin_free(ids);
    fin_point_tree_destroy(&tree_);
    return status;
}

void fin_point_tree_destroy(fin_point_tree **tree_)
{
    if (!tree_ || !*tree_)
        return;
    tree_free(&(*tree_)->t);
    fin_free((*tree_)->xyz);
    fin_free((*tree_)->ids);
    fin_free(*tree_);
    *tree_ = NULL;
}

int64_t fin_point_tree_nearest(const fin_point_tree *tree_, const double *p, double *distance2)
{
    if (distance2)
        *distance2 = INFINITY;
    if (tree_->t.n_items == 0)
        return -1;
    double best2 = INFINITY;
    int64_t best = -1;
    uint32_t stack[STACK_SIZE];
    int top = 0;
    stack[top++] = 0;
    const tree_node *nodes = tree_->t.nodes;
    while (top > 0) {
        const tree_node *node = &nodes[stack[--top]];
        if (box_distance2(node, p) > best2 * (1 + PRUNE_SLACK))
            continue;
        if (node->count > 0) {
            for (size_t i = node->first; i < (size_t)node->first + node->count; i++) {
                double d2 = fin_geom_distance2(p, tree_->xyz + 3 * i);
                int64_t id = tree_->ids[i];
                if (d2 < best2 || (d2 == best2 && id < best)) {
                    best2 = d2;
                    best = id;
                }
            }
            continue;
        }
        push_children(nodes, node, p, best2 * (1 + PRUNE_SLACK), stack, &top);
    }
    if (distance2)
        *distance2 = best2;
    return best;
}
