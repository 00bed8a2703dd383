/* enforce_gap.h: the shape-enforcement traction on one FE face and its
 * consistent linearization (paper Section 2.1.2, Eqs. for x_Target and g).
 *
 * At each Gauss point of the current FE face (bilinear quad; a triangle as
 * the degenerate quad a b c c) with position x and unit normal n = m/|m|,
 * m = x,xi x x,eta, the line x + s n is intersected with the target surface
 * (nearest hit on either side within the search radius).  The gap is
 *     g = (x_T - x) . n = s,
 * and the traction t = (lambda + eps g) n acts on the face (attractive and
 * repulsive: the paper's "tension" flag), lambda being the augmented-
 * Lagrangian multiplier of that Gauss point (0 for pure penalty).  With
 * t dA = (lambda + eps g) m dxi deta the nodal forces are
 *     f_a = sum_gp w N_a (lambda + eps g) m.
 * On the hit target triangle (plane through p0 with normal N; the sign of N
 * drops out, so the target's normal orientation does not matter)
 *     g = (p0 - x).N |m| / (m.N),
 * whose variation, with the hit moving in the target plane, is
 *     dg = -(N.dx)/(n.N) + (g/|m|) (n - N/(n.N)) . dm,
 *     dm = dx,xi x x,eta + x,xi x dx,eta.
 * Target ramp: with start_share = 1 - r (r the ramp, 0 -> 1) the traction acts
 * on g - (1 - r) g_0, g_0 the point's gap at the start: zero at the start, the
 * full gap at r = 1, as if the target moved from the FE surface to its place;
 * g_0 is a constant, so the tangent is the same.
 * With gap_saturation g_s > 0 the traction is (lambda + eps g_s tanh(g/g_s)) n:
 * eps g for |g| << g_s, at most eps g_s far away, and in the tangent dg is
 * scaled by 1 - tanh^2 (the normal-rotation part eps g dn/dx, which for gaps
 * of several element sizes outweighs eps itself and makes the tangent
 * indefinite, stays bounded).
 * The tangent K = df/dx is exact for a hit that stays on one target triangle
 * (it is not symmetric).  Hits at grazing incidence (|n.N| < the cosine
 * limit) are rejected: the gap along n is ill-defined there.
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#ifndef FIN_ENFORCE_GAP_H
#define FIN_ENFORCE_GAP_H

#include "bvh.h"

#include <math.h>
#include <stdint.h>

/** Smallest |n.N| accepted for a hit (about 84 degrees between the normals). */
#define FIN_ENFORCE_MIN_COSINE 0.1

/** The rigid target surface. */
typedef struct fin_enforce_target {
    const fin_bvh *bvh;        /* over the target triangles */
    const double *points;      /* target points (3 per point, mm) */
    const int64_t *triangles;  /* 3 ids per triangle, as given to the BVH */
    double search_radius;      /* mm: hits farther along the normal are ignored */
    int repulsive_only;        /* 1: traction only where lambda + eps g < 0 (the target lies
                                  behind the face, against n: the paper's tension flag off) */
    int frozen;                /* 1: no ray query; each Gauss point keeps the triangle of its
                                  last hit (its plane; none without one) */
    double gap_saturation;     /* mm: g_s of the saturated gap g_s tanh(g / g_s); 0: linear */
    double start_share;        /* share (0..1) of each point's starting gap taken off its gap
                                  (the target ramp: 1 - ramp; 0 otherwise) */
} fin_enforce_target;


/** Per Gauss point state (4 per face). */
typedef struct fin_enforce_point {
    double lambda;      /* AL multiplier (MPa), input */
    double gap_start;   /* mm: gap at the start of the enforcement (0 without a hit then), input */
    double gap;         /* mm, output (0 without a hit) */
    int64_t triangle;   /* hit target triangle, -1 for none; output (input when frozen) */
    double weight_area; /* current area represented by the point (mm^2), output */
} fin_enforce_point;

/**
 * The gap the traction acts with at a point whose geometric gap is @p gap:
 * g = gap - start_share gap_start (the target ramp), then g itself, or
 * g_s tanh(g / g_s) with g_s = target->gap_saturation > 0 (the same for
 * |g| << g_s, bounded by g_s).  @p slope (may be NULL) gets its derivative
 * in gap (1, or 1 - tanh^2).
 */
static inline double fin_enforce_traction_gap(const fin_enforce_target *target,
                                              const fin_enforce_point *point, double gap,
                                              double *slope)
{
    gap -= target->start_share * point->gap_start;
    double gs = target->gap_saturation;
    if (!(gs > 0.0)) {
        if (slope)
            *slope = 1.0;
        return gap;
    }
    double th = tanh(gap / gs);
    if (slope)
        *slope = 1.0 - th * th;
    return gs * th;
}

/**
 * Forces and tangent of the enforcement traction on one face.
 * @param[in]     target   the target surface
 * @param[in]     x        current face nodes (4 x 3, mm)
 * @param[in]     penalty  eps (MPa/mm), >= 0
 * @param[in,out] points   4 Gauss point states (lambda in; gap, hit out)
 * @param[out]    f        nodal forces on the face (12, N), added to the external load
 * @param[out]    K        df/dx (12 x 12 row-major), may be NULL
 * @return number of Gauss points with a hit (0..4)
 */
int fin_enforce_face(const fin_enforce_target *target, const double x[12], double penalty,
                     fin_enforce_point points[4], double f[12], double K[144]);

#endif /* FIN_ENFORCE_GAP_H */
