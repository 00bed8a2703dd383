/* geom.h: small geometry kernels on double-precision points (mm).
 *
 * Triangle normals, areas and centroids; quad (bilinear cell) areas,
 * centroids and centre normals; the closest point of a triangle to a point
 * with its barycentric coordinates (Ericson, Real-Time Collision Detection,
 * 2005, section 5.1.5: Voronoi regions of vertices, edges and face);
 * ray-triangle intersection (Moller & Trumbore, J. Graphics Tools 2(1),
 * 1997), double-sided, with an edge test that accepts barycentrics down to
 * -FIN_GEOM_EDGE_EPS so that a ray through a shared edge or vertex hits at
 * least one of the triangles that share it; the best-fit plane of a point
 * set (centroid and the eigenvector of the smallest eigenvalue of the
 * scatter matrix, Jacobi rotations).
 *
 * Conventions: a point is double[3]; a triangle is given by three points
 * a, b, c; barycentrics (u, v, w) weight a, b, c (u + v + w = 1); a quad
 * is a, b, c, d in cyclic order.  Squared distances are computed as
 * dx*dx + dy*dy + dz*dz in that order (fin_geom_distance2), so that
 * every query that compares distances (BVH, kd-tree, brute force in the
 * tests) rounds the same way.
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#ifndef FIN_GEOM_H
#define FIN_GEOM_H

#include <stddef.h>

/** Barycentric slack of the ray-triangle edge test (dimensionless). */
#define FIN_GEOM_EDGE_EPS 1e-12

/** Squared Euclidean distance |p - q|^2, summed x, y, z in that order. */
static inline double fin_geom_distance2(const double *p, const double *q)
{
    double dx = p[0] - q[0], dy = p[1] - q[1], dz = p[2] - q[2];
    return dx * dx + dy * dy + dz * dz;
}

/** Dot product of two 3-vectors. */
static inline double fin_geom_dot(const double *a, const double *b)
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/** out = a x b (out may not alias a or b). */
static inline void fin_geom_cross(const double *a, const double *b, double *out)
{
    out[0] = a[1] * b[2] - a[2] * b[1];
    out[1] = a[2] * b[0] - a[0] * b[2];
    out[2] = a[0] * b[1] - a[1] * b[0];
}

/** Euclidean norm of a 3-vector. */
double fin_geom_norm(const double *a);

/**
 * Normalize @p a in place.  Returns its former length (0 leaves @p a as is:
 * the caller decides what a degenerate vector means).
 */
double fin_geom_normalize(double *a);

/** Area vector (b - a) x (c - a) / 2 of a triangle (its length is the area, mm^2). */
void fin_geom_triangle_area_vector(const double *a, const double *b, const double *c,
                                   double *out);

/** Area of a triangle (mm^2). */
double fin_geom_triangle_area(const double *a, const double *b, const double *c);

/**
 * Unit normal of a triangle, (b - a) x (c - a) normalized.  Returns the
 * area (mm^2); for a degenerate triangle (area 0) the normal is (0, 0, 0).
 */
double fin_geom_triangle_normal(const double *a, const double *b, const double *c,
                                double *normal);

/** Centroid (a + b + c) / 3. */
void fin_geom_triangle_centroid(const double *a, const double *b, const double *c,
                                double *out);

/**
 * Vector area of a quad a b c d: (c - a) x (d - b) / 2 (exact for any
 * bilinear quad: it is the integral of the area vector over the cell).
 */
void fin_geom_quad_area_vector(const double *a, const double *b, const double *c,
                               const double *d, double *out);

/** |vector area| of a quad (its area when planar, mm^2). */
double fin_geom_quad_area(const double *a, const double *b, const double *c, const double *d);

/**
 * Unit normal of a quad at its centre, (c - a) x (d - b) normalized (the
 * normal of the bilinear surface at xi = eta = 0).  Returns |vector area|;
 * normal (0, 0, 0) if that is 0.
 */
double fin_geom_quad_normal(const double *a, const double *b, const double *c, const double *d,
                            double *normal);

/**
 * 1 if the bilinear quad a b c d is folded, a bow-tie or a dart: the normal at
 * some corner, (x_next - x_k) x (x_previous - x_k), points against the normal
 * at the centre, (c - a) x (d - b), so that the map from the parent square is
 * not one-to-one (its Jacobian changes sign inside the cell), or the centre
 * normal is zero (a symmetric bow-tie, a collapsed cell).  0 otherwise.
 */
int fin_geom_quad_folded(const double *a, const double *b, const double *c, const double *d);

/** Vertex centroid (a + b + c + d) / 4 (the bilinear cell's centre point). */
void fin_geom_quad_centroid(const double *a, const double *b, const double *c, const double *d,
                            double *out);

/**
 * Closest point of triangle a b c to @p p.  @p closest (may be NULL)
 * receives the point, @p bary (may be NULL) its barycentrics (u, v, w) of
 * a, b, c, each in [0, 1].  Returns the squared distance |p - closest|^2
 * computed with fin_geom_distance2.  Degenerate triangles (collinear or
 * coincident vertices) are handled: the result is the closest point of the
 * segment or point they collapse to.
 */
double fin_geom_closest_point_triangle(const double *p, const double *a, const double *b,
                                       const double *c, double *closest, double *bary);

/** A ray-triangle hit. */
typedef struct fin_geom_hit {
    double t;        /**< ray parameter: hit point = origin + t dir (mm if |dir| = 1) */
    double u, v, w;  /**< barycentrics of a, b, c at the hit */
} fin_geom_hit;

/**
 * Intersect the line origin + t dir (any t: the caller restricts the sign)
 * with triangle a b c, either side (double-sided Moller-Trumbore).  Returns 1
 * and fills @p hit on a hit, 0 if the line misses or is parallel to the
 * triangle's plane (|det| <= 1e-14 |dir| |b - a| |c - a|) or the triangle is
 * degenerate.
 * The edge test accepts barycentrics >= -FIN_GEOM_EDGE_EPS (clamped to
 * [0, 1] in @p hit) so that rays through an edge or vertex never fall
 * between two triangles.
 */
int fin_geom_ray_triangle(const double *origin, const double *dir, const double *a,
                          const double *b, const double *c, fin_geom_hit *hit);

/**
 * Best-fit plane of @p n points (3*n coordinates): @p centroid the mean,
 * @p normal the unit eigenvector of the smallest eigenvalue of the scatter
 * matrix sum (x - c)(x - c)^T (least squares of the orthogonal distances).
 * The sign of @p normal is chosen with its largest component positive.
 * Returns FIN_OK, or FIN_ERR_INPUT for n < 3 or points that are all
 * coincident (no plane).  For collinear points any normal perpendicular to
 * the line is returned.
 */
int fin_geom_best_fit_plane(size_t n, const double *points, double *centroid, double *normal);

/**
 * Eigen decomposition of a symmetric 3x3 matrix (row major, 9 values) by
 * cyclic Jacobi rotations: @p values ascending, @p vectors row k = the unit
 * eigenvector of values[k].
 */
void fin_geom_symmetric_eigen3(const double *matrix, double *values, double *vectors);

#endif /* FIN_GEOM_H */
