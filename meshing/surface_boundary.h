/* surface_boundary.h: the free edge an image shows, from a segmented surface.
 *
 * A mid-systolic leaflet surface segmented from an image (the target) is open
 * along the annulus and along the free edge: its boundary edges (edges of one
 * triangle or quad) form closed loops.  fin_surface_boundary_loops walks them;
 * fin_surface_free_edge takes the loop nearest the systolic annulus curve (by mean
 * distance of its vertices) as the annulus's and the longest of the others as the
 * systolic free edge (a hole in a segmentation is a short loop), runs it the way
 * the diastolic free-edge curve runs (by the way its vertices' nearest annulus points
 * go round: a closed valve's folded free edge has no reliable vector area), and estimates
 * where the commissures sit on it: the free edge comes nearest the annulus at
 * the commissures (the seams between leaflets are its shortest reach), so the
 * estimates are the deepest local minima of the distance to the annulus curve
 * along the loop, at least a loop length / (3 n) apart, each refined to the
 * curve's own nearest point (golden section between the samples beside it).
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#ifndef FIN_SURFACE_BOUNDARY_H
#define FIN_SURFACE_BOUNDARY_H

#include "curve.h"
#include "mesh.h"

#include <stddef.h>

/** Boundary loops of a surface mesh: loop k is vertices[start[k] .. start[k+1]-1], in order. */
typedef struct fin_boundary_loops {
    size_t count;
    size_t *start;   /**< count + 1 offsets into vertices */
    int64_t *vertices;
} fin_boundary_loops;

/**
 * The boundary loops of @p surface.  Errors (naming @p where): a boundary vertex with
 * other than two boundary edges (a pinched or non-manifold boundary), an open chain.
 */
int fin_surface_boundary_loops(const fin_mesh *surface, const char *where, fin_boundary_loops *loops);
void fin_boundary_loops_clear(fin_boundary_loops *loops);

/**
 * The systolic free edge of @p surface (see the file comment) as a closed curve running
 * the way @p diastolic_free_edge does, and (when @p n_commissures > 0) the arc lengths
 * @p s_commissures (n values, along the returned curve, ascending) of the estimated
 * commissures.  @p annulus is the systolic annulus.  Errors: a loop that does not wind
 * round the annulus (no direction to tell), fewer than two boundary
 * loops (nothing to tell the free edge from the annulus by), a loop of fewer than 3
 * vertices, fewer local minima than commissures.
 */
int fin_surface_free_edge(const fin_mesh *surface, const fin_curve *annulus, const fin_curve *diastolic_free_edge,
                          size_t n_commissures, const char *where, fin_curve **free_edge, double *s_commissures);

/**
 * The same commissure estimate on any closed curve: the @p n deepest local minima of
 * the distance to @p annulus at the curve's control points, at least length / (3 n)
 * apart, as ascending arc lengths.  Error: fewer than @p n such minima.
 */
int fin_curve_commissures_nearest_annulus(const fin_curve *curve, const fin_curve *annulus, size_t n,
                                          const char *where, double *s_commissures);

#endif /* FIN_SURFACE_BOUNDARY_H */
