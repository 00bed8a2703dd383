/* edge_slide.h: a prescribed free edge let slide along its curve during the
 * shape enforcement ([enforce] free_edge = slide).
 *
 * A free edge read off an image (finesse-annulus --free-edge, from curves or
 * from the target's boundary) says where the systolic edge lies, not which
 * diastolic node went where: the arc-length map that finesse-annulus makes is
 * one guess.  Here the free-edge nodes (not on the annulus) are released and
 * each is held on the polyline C through the mapped positions of the mesh's
 * free-edge segments (the curve the forward run prescribed), free to move
 * along it:
 *
 *     f = k (P(x) - x),   P(x) the point of C nearest x,
 *
 * a penalty of stiffness k per node (N/mm).  Its tangent (dR/dx, R = -f) is
 *     K = k (I - t t^T)   when P lies inside a segment of unit direction t
 *                         (dP/dx = t t^T: the foot slides with x),
 *     K = k I             when P is a vertex (dP/dx = 0),
 * symmetric.  The distance to C is continuous; its foot jumps only on C's
 * medial axis, far from a node that starts on C.  Not ramped: the nodes start
 * on C (the forward run put them there), so k acts from the first iteration
 * and the pressure cannot blow the released edge away.
 *
 * Without a prescribed edge (a CEF forward run, whose free edge ends where
 * the CEF and the pressure left it) the curve can come from a free-edge file
 * instead (finesse-annulus --free-edge: the systolic free-edge curve or the
 * target's boundary) and the free-edge nodes, free already, are pulled onto it:
 * the same f and K, but the nodes start off C, so k is ramped in with the
 * enforcement penalty (k ramp(t), ramp(t) = t in the step's pseudo-time, as
 * enforcement.h), and the end nodes on the annulus stay where the annulus
 * motion puts them.
 *
 * k = scale * eps * A_node, eps the enforcement penalty (MPa/mm) and A_node
 * the node's share of its cells' reference area (a quarter of each quad, a
 * third of each triangle): the same stiffness per area as the surface
 * enforcement, times [enforce] free_edge_penalty_scale (default 100: on the
 * Texas healthy valve, whose edge carries the chordal load, 10 left the nodes
 * 0.22 mm (median) off C, 100 left them 0.026 mm off).
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#ifndef FIN_EDGE_SLIDE_H
#define FIN_EDGE_SLIDE_H

#include "mesh.h"
#include "model.h"

#include <stddef.h>
#include <stdint.h>

typedef struct fin_edge_slide {
    size_t n_nodes;      /* sliding nodes */
    int64_t *node;       /* their model node indices */
    double *stiffness;   /* k per node (N/mm) */
    double *start;       /* 3 per node: the position at the start (mm) */
    size_t n_segments;
    double *segments;    /* 6 per segment: the curve's end points (mm) */
    int ramp;            /* k ramped in with the pseudo-time (the curve mode) */
} fin_edge_slide;

/**
 * The pull of the polyline @p segments (6 doubles each) on a point @p x with
 * stiffness @p k: force @p f = k (P - x) and, if @p K is not NULL, the
 * tangent K = -df/dx (3 x 3, row-major; see above).  Returns the distance
 * |P - x| (mm).
 */
double fin_edge_slide_pull(const double *segments, size_t n_segments, const double x[3], double k,
                           double f[3], double K[9]);

/**
 * Build the sliding edge of @p model (set up by fin_setup_model with a
 * prescribed free edge, before fin_model_finalize): the curve through
 * X + prescribed displacement of the end nodes of @p mesh's free-edge
 * segments, and the free-edge nodes not tagged annulus released (dofs 0-2
 * free again) and held on it with k = @p scale * @p penalty * A_node.
 * An error when the mesh has no free-edge segment or no node to release.
 */
int fin_edge_slide_create(fin_model *model, const fin_mesh *mesh, double penalty, double scale,
                          fin_edge_slide **out);

/**
 * The curve mode: the curve through X + @p curve_displacement (3 per mesh
 * point) of the end nodes of @p mesh's free-edge segments; the free-edge nodes
 * not tagged annulus, free dofs of @p model (no prescribed edge), pulled onto
 * it with k = @p scale * @p penalty * A_node, ramped in with the pseudo-time
 * when @p ramp.  Call after the forward state is read (the start positions).
 * An error when the mesh has no free-edge segment, no node to pull, or a
 * free-edge node whose translations are fixed.
 */
int fin_edge_slide_create_curve(fin_model *model, const fin_mesh *mesh, const double *curve_displacement,
                                double penalty, double scale, int ramp, fin_edge_slide **out);

void fin_edge_slide_destroy(fin_edge_slide **slide);

/** Model hook (model.h): the pulls of every sliding node into R and K. */
int fin_edge_slide_assemble(void *slide, const fin_model *model, const double *state, double time,
                            double *R, int tangent);

/**
 * After a solve at @p state: the nodes' distance to the curve and how far
 * each moved from its start (median and largest, mm).
 */
void fin_edge_slide_stats(const fin_edge_slide *slide, const fin_model *model, const double *state,
                          double *distance_median, double *distance_max, double *moved_median,
                          double *moved_max);

#endif
