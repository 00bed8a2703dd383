/* target_surface.h: a triangulated target surface from a forward result.
 *
 * Deformed mid-surface x = X + displacement of every cell that is not in a
 * removed region (cell arrays named in the settings, value != 0).
 *
 * Plain: each triangle as is, each quad split along its 0-2 diagonal, on the
 * FE nodes.
 *
 * Re-meshed ("medial dual", shares no node with the FE mesh): the vertices
 * are the cell centres (corner averages: the bilinear quad's point at
 * xi = eta = 0) and the edge midpoints (on the straight FE edges), so every
 * vertex lies on the deformed FE surface.  Each cell gives the triangles
 * (centre, m_k, m_k+1) between consecutive edge midpoints (its inner
 * diamond); the corner triangles (v, m, m') around each FE node v are
 * replaced by a fan over the ring of midpoints around v, which drops v and
 * cuts its corner by a chord (distance O(h^2 curvature), the size of the
 * FE surface's own discretisation error).  At the boundary the surface then
 * ends at the chords between consecutive boundary-edge midpoints.
 *
 * Noise: each vertex moves by sigma * N(0,1) along its area-weighted vertex
 * normal (GSL mt19937 seeded with the given seed: the same seed gives the same surface).
 *
 * Carried curve (fin_target_carry_curve): the systolic free-edge curve an image
 * would show, for a prescribed free edge from curves (finesse-annulus --free-edge):
 * each control point of the diastolic free-edge curve is projected onto the
 * nearest mesh edge whose two nodes are tagged free_edge (reference frame) and
 * moved with the linear interpolation of their displacements.  Only the curve's
 * shape and its commissures (control points it shares with the diastolic curve)
 * are used downstream, not where each control point came from: finesse-annulus
 * maps nodes by relative arc length between the commissures.
 *
 * Densified curve (fin_target_densify_curve): an image at the mesh's resolution
 * sees the folds of a closed valve's free edge between the clicked points; a
 * spline through the carried control points alone cuts across them (TC3, 2 mm:
 * 12 % short, and the prescribed edge then crushes the rows behind it).  The
 * dense curve's points are the mesh nodes tagged free_edge within
 * FIN_TARGET_CURVE_TOLERANCE of the curve, in the order of their arc length along
 * it: the mesh's own free-edge polyline, which a carry moves exactly with the
 * nodal displacements.  (The curve's own control points are left out: they lie up
 * to a fifth of a millimetre off the mesh's chords on a 2 mm mesh, and carried
 * with that offset unrotated where the edge folds they made the polyline zigzag,
 * the mapped free edge wrinkle by 0.15 mm node to node and the forward fail.)
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#ifndef FIN_TARGET_SURFACE_H
#define FIN_TARGET_SURFACE_H

#include "markups.h"
#include "mesh.h"

enum { FIN_TARGET_MAX_REMOVE = 8 };
/** mm: a free-edge node this near the curve lies on it (the loft puts its free-edge nodes
 * on the curve to well under a micrometre; a node of another leaflet's edge is far off). */
#define FIN_TARGET_CURVE_TOLERANCE 0.5

typedef struct fin_target_settings {
    int remesh;                   /**< 1: medial-dual re-mesh (no shared node) */
    double noise_sigma;           /**< mm; 0: none */
    unsigned long seed;           /**< noise seed */
    size_t n_remove;
    const char *remove[FIN_TARGET_MAX_REMOVE]; /**< cell arrays whose cells are left out */
} fin_target_settings;

/**
 * Build the target from @p forward (needs point array "displacement").
 * The output carries the input's metadata; @p min_node_distance (may be
 * NULL) gets the smallest distance from a target vertex to an FE node, mm.
 */
int fin_target_build(const fin_mesh *forward, const fin_target_settings *settings, fin_mesh **out,
                     double *min_node_distance);

/**
 * Carry @p curve (control points on the reference free edge) with @p forward's
 * point array "displacement" (see above) into a new markup of the same type.
 * @p where (the forward's file name) starts the error messages.  @p max_off (may be NULL) gets the largest distance of a control point from the
 * free-edge edges, mm.  Errors: no int point array free_edge, no edge with both
 * nodes on the free edge, no displacement.
 */
int fin_target_carry_curve(const fin_mesh *forward, const fin_markup *curve, const char *where, fin_markup **out,
                           double *max_off);

/**
 * The mesh nodes tagged free_edge within FIN_TARGET_CURVE_TOLERANCE of @p curve (an
 * open or closed curve on the reference free edge), ordered by arc length along it,
 * as a markup of the curve's type and name (unlabelled points).  Errors: a point list,
 * no int point array free_edge, fewer than 3 such nodes, a curve fin_curve_create
 * refuses.
 */
int fin_target_densify_curve(const fin_mesh *forward, const fin_markup *curve, const char *where, fin_markup **out);

#endif /* FIN_TARGET_SURFACE_H */
