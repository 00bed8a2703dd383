/* lofting.h: quad shell meshes lofted between an annulus and a free-edge curve,
 * the O-grid disc of a single closed boundary, and the region tags.
 *
 * Closed valve (annulus and free edge both closed, k >= 1 commissures on each):
 * the circumference is split at the commissures into k segments; in segment j
 * the annulus point at relative arc position q in [0,1] between commissures
 * j and j+1 is joined by a straight ruling to the free-edge point at the same
 * relative position q (arc-length correspondence anchored at the commissures).
 * Nodes x(q, v) = (1 - v) A(q) + v F(q), v = row/m.  Columns per segment
 * n_j = ceil(max(L_A,j, L_F,j) / h) (>= 2), rows m = round(mean ruling / h) (>= 2)
 * unless counts are given.
 *
 * Open pairs (one leaflet per pair, TC2): the same with q along each pair from
 * its start, no shared nodes between leaflets.
 *
 * Disc (TC1): a central block and four ring blocks (O-grid).  The boundary is
 * split at the quarter points of its arc length; the central block's corners
 * are the centroid + alpha (B - centroid) at those points, its edges blend the
 * straight corner-to-corner line with the scaled boundary (weight beta), and
 * every block is filled by bilinearly blended transfinite (Coons)
 * interpolation (Gordon & Hall 1973), with straight radial block edges.
 *
 * Tags (mesh.h conventions): point arrays "annulus", "free_edge"; cell arrays
 * "leaflet" (1..k from the first commissure in the annulus direction),
 * "commissure" (cell centre within commissure_band of a commissure,
 * arc length along the circumferential line through the cell), "coaptation"
 * (within coaptation_band of the free edge along the ruling), "belly"
 * (|q - 1/2| <= f/2 and |v - 1/2| <= f/2 with f = belly_fraction, not in the
 * other two; for a disc: centre within f R of the centroid); node sets
 * "annulus", "free_edge"; cell sets "leaflet_<i>", "commissure", "coaptation", "belly".
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#ifndef FIN_LOFTING_H
#define FIN_LOFTING_H

#include "curve.h"
#include "mesh.h"

/** Settings of the loft and the tags. */
typedef struct fin_loft_settings {
    double element_size;       /**< target edge length, mm (used when counts are 0) */
    int circumferential;       /**< elements around the whole valve (closed) / along each leaflet (open) / per quarter (disc); 0: from element_size */
    int radial;                /**< elements from annulus to free edge (disc: ring layers); 0: from element_size */
    double commissure_band;    /**< arc length on each side of a commissure tagged commissure, mm */
    double coaptation_band;  /**< height of the coaptation band above the free edge, mm */
    double belly_fraction;     /**< central fraction of each leaflet tagged belly, - */
    double atrium[3];          /**< direction toward the atrium (any length); 0,0,0: infer */
    int smoothing_iterations;  /**< whole-valve loft: sliding Laplacian passes on the ruled surface (0: none) */
} fin_loft_settings;

/** Defaults: 1 mm, counts from size, 3 mm on each side of a commissure, 3 mm coaptation band, 0.5 belly. */
void fin_loft_settings_default(fin_loft_settings *settings);

/** Per-cell coordinates from which the region tags are made (see fin_tags_apply). */
typedef struct fin_cell_coordinates {
    int leaflet;                /**< 1.. */
    double q;                   /**< relative circumferential position in the leaflet, 0..1 */
    double v;                   /**< relative position annulus (0) -> free edge (1) */
    double commissure_distance; /**< arc length to the nearest commissure, mm (INFINITY: none) */
    double free_edge_distance;  /**< distance to the free edge, mm (INFINITY: none) */
} fin_cell_coordinates;

/**
 * Locate commissure points on a curve: the arc length of each point's
 * projection.  A point farther than @p tolerance (mm) from the curve is an
 * error naming @p where and the point's label or number.
 */
int fin_commissures_locate(const fin_curve *curve, const double *points, size_t n,
                           const char *const *labels, double tolerance, const char *where,
                           double *arclength);

/**
 * Order commissures along two closed curves: sA (annulus, n values) is
 * sorted along the annulus starting from the first given point; sF (free
 * edge) is matched to it by label when @p labels_a / @p labels_f are both
 * given and agree, else by the cyclic shift that minimises the distance
 * between matched points.  Matched commissures must come in the same cyclic
 * order along both curves: if they come in reverse order the curves run in
 * opposite directions, which is an error.  On return sA[j], sF[j] are the
 * j-th commissure on each curve; @p order_out (may be NULL) gets the input
 * index of the j-th annulus commissure.
 */
int fin_commissures_order(const fin_curve *annulus, double *sA, const char *const *labels_a,
                          const fin_curve *free_edge, double *sF, const char *const *labels_f,
                          size_t n, size_t *order_out);

/**
 * Check that two curves run the same way: closed curves by the sign of the
 * dot product of their vector areas, open ones by which ends are nearer.
 */
int fin_curves_check_direction(const fin_curve *annulus, const fin_curve *free_edge, const char *where);

/** Loft a closed valve (see the file comment); @p sA, @p sF from fin_commissures_order. */
int fin_loft_valve(const fin_curve *annulus, const fin_curve *free_edge, const double *sA,
                   const double *sF, size_t n_commissures, const fin_loft_settings *settings,
                   fin_mesh **out);

/** Loft @p n open pairs (one leaflet each). */
int fin_loft_leaflets(const fin_curve *const *annulus, const fin_curve *const *free_edge, size_t n,
                      const fin_loft_settings *settings, fin_mesh **out);

/** Fill a closed boundary curve with an O-grid of quads. */
int fin_loft_disc(const fin_curve *boundary, const fin_loft_settings *settings, fin_mesh **out);

/**
 * Orient every cell so that its normal points to the atrial side: after
 * making neighbouring cells agree, all cells are reversed when the
 * area-weighted vote of sign(n . (P - c)) is negative, c each cell's centroid,
 * P = the points' centroid + 2 L @p atrium (L their RMS distance from it).
 * Error if the surface is not orientable.
 */
int fin_mesh_orient(fin_mesh *mesh, const double atrium[3]);

/**
 * Write the region tags (cell arrays and sets) from per-cell coordinates;
 * point arrays/sets "annulus" and "free_edge" from the 0/1 flags given.
 */
int fin_tags_apply(fin_mesh *mesh, const fin_cell_coordinates *cells, const int *annulus,
                   const int *free_edge, const fin_loft_settings *settings, int disc);

/**
 * Tag an existing mesh (import): boundary nodes within @p tolerance (mm) of
 * the annulus curve are annulus, the other boundary nodes free edge; cells get
 * coordinates from their centroid's projections onto the annulus and the free
 * edge (curve if given, else the free-edge boundary nodes), interpolated
 * between the two by the distances (see meshing.md).
 * @param sA, sF ordered commissure arc lengths (sF may be NULL if free_edge is NULL)
 */
int fin_tags_import(fin_mesh *mesh, const fin_curve *annulus, const fin_curve *free_edge,
                    const double *sA, const double *sF, size_t n_commissures, double tolerance,
                    const fin_loft_settings *settings);

/**
 * The direction toward the atrium inferred from the curves: the annulus'
 * right-hand normal (vector area), flipped to point away from the free edge.
 */
void fin_atrium_direction(const fin_curve *annulus, const fin_curve *free_edge, double atrium[3]);

#endif /* FIN_LOFTING_H */
