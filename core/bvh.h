/* bvh.h: bounding-volume hierarchies for surface queries, in double precision.
 *
 * fin_bvh: a BVH over the triangles of a surface (axis-aligned boxes, median
 * split of the triangle centroids along the longest axis, up to 8 triangles
 * per leaf).  Queries:
 *   - nearest point of the surface to a point within a maximum distance
 *     (the closest point on the triangles, not the nearest vertex), with the
 *     triangle and its barycentrics;
 *   - range queries: every triangle within a distance of a point;
 *   - ray (line) queries: the nearest hit along +dir and the nearest hit
 *     along -dir within a maximum distance (what a gap function along a
 *     normal needs: the target may lie on either side).
 * The tree keeps its topology and refits its boxes when the points move
 * (fin_bvh_refit: O(n), meant for every Newton iteration); rebuild with a
 * new fin_bvh_create when the points moved so far that queries slow down.
 *
 * fin_point_tree: a kd-tree (the same builder: boxes over points, median
 * split) for nearest-node queries.
 *
 * Exactness: pruning is conservative (boxes are padded, a box is skipped only
 * when its lower bound exceeds the best distance found so far by a relative
 * 1e-10), so every query returns exactly what a brute-force loop over all
 * triangles / points with the same kernels (fin_geom_closest_point_triangle,
 * fin_geom_ray_triangle, fin_geom_distance2) returns, including the
 * tie-break: among equal distances (or equal ray parameters) the lowest
 * triangle / point index wins.
 *
 * All queries are read-only and safe to call from many OpenMP threads.
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#ifndef FIN_BVH_H
#define FIN_BVH_H

#include <stddef.h>
#include <stdint.h>

typedef struct fin_bvh fin_bvh;

/** Result of a nearest-point query. */
typedef struct fin_bvh_nearest {
    int64_t triangle;  /**< index into the triangle list given to create; -1 if none found */
    double point[3];   /**< closest point on that triangle (mm) */
    double bary[3];    /**< its barycentrics of the triangle's vertices 0, 1, 2 */
    double distance2;  /**< squared distance (mm^2) */
} fin_bvh_nearest;

/** Result of a ray query in one direction. */
typedef struct fin_bvh_hit {
    int64_t triangle;  /**< -1 if no hit within the distance */
    double t;          /**< hit = origin + t dir (t >= 0 along +dir, t < 0 along -dir) */
    double point[3];   /**< hit point (mm) */
    double bary[3];    /**< barycentrics of the triangle's vertices 0, 1, 2 */
} fin_bvh_hit;

/**
 * Build a BVH over @p n_triangles triangles (3 point ids each, copied) of
 * the points @p points (3*n_points, mm; read now and by every query, so they
 * must stay alive until the next refit or destroy).  Ids out of range are
 * FIN_ERR_INPUT naming the triangle; zero triangles give an empty tree whose
 * queries find nothing.
 */
int fin_bvh_create(size_t n_points, const double *points, size_t n_triangles,
                   const int64_t *triangles, fin_bvh **out);

/** Free; accepts NULL and *bvh == NULL; sets *bvh = NULL. */
void fin_bvh_destroy(fin_bvh **bvh);

/**
 * The points moved: recompute every box from @p points (same count as at
 * create; may be a different array, which queries then read).  Non-finite
 * coordinates are FIN_ERR_NUMERIC naming the point.
 */
int fin_bvh_refit(fin_bvh *bvh, const double *points);

/** Number of triangles. */
size_t fin_bvh_triangle_count(const fin_bvh *bvh);

/**
 * Closest point of the surface to @p p within @p max_distance (mm; INFINITY
 * for no limit; a triangle at exactly max_distance counts).  Returns 1 and
 * fills @p out when found, 0 otherwise (out->triangle = -1).
 */
int fin_bvh_nearest_point(const fin_bvh *bvh, const double *p, double max_distance,
                          fin_bvh_nearest *out);

/**
 * Intersect the line origin + t dir with the surface (either side of each
 * triangle, fin_geom_ray_triangle).  @p forward (may be NULL) receives the
 * hit with the smallest t >= 0, @p backward (may be NULL) the hit with the
 * largest t < 0, each only when |t| |dir| <= @p max_distance (mm).  Returns
 * the number of directions with a hit (0, 1, 2).
 */
int fin_bvh_ray(const fin_bvh *bvh, const double *origin, const double *dir, double max_distance,
                fin_bvh_hit *forward, fin_bvh_hit *backward);

/**
 * Range query: the triangles whose closest point to @p p lies within
 * @p radius (mm; a triangle at exactly radius counts), in ascending index
 * order.  At most @p capacity ids are stored in @p ids (may be NULL when
 * capacity is 0); the return value is the number found, which may exceed
 * capacity (call again with a larger buffer).  Thread-safe like the others.
 */
size_t fin_bvh_within(const fin_bvh *bvh, const double *p, double radius, int64_t *ids, size_t capacity);

typedef struct fin_point_tree fin_point_tree;

/**
 * Build a kd-tree over the points @p points (3*n, mm; copied) for which
 * @p use[i] != 0 (@p use NULL: all points).  Non-finite coordinates are
 * FIN_ERR_INPUT naming the point.
 */
int fin_point_tree_create(size_t n, const double *points, const unsigned char *use,
                          fin_point_tree **out);

/** Free; accepts NULL and *tree == NULL; sets *tree = NULL. */
void fin_point_tree_destroy(fin_point_tree **tree);

/**
 * Index of the point nearest to @p p (squared distance fin_geom_distance2,
 * lowest index on ties), or -1 when the tree is empty; @p distance2 (may be
 * NULL) receives its squared distance (mm^2).
 */
int64_t fin_point_tree_nearest(const fin_point_tree *tree, const double *p, double *distance2);

#endif /* FIN_BVH_H */
