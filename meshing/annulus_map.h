/* annulus_map.h: prescribed annular displacement from two annulus curves.
 *
 * Each annulus node X is projected onto the diastolic curve (arc length s).
 * Its position relative to the commissures is theta = j + f, where
 * s lies between commissures j and j+1 of the diastolic curve and
 * f = (s - s_j) / (s_{j+1} - s_j) (forward arc lengths; one commissure: the
 * whole perimeter from it; none: from the curve's start).  The systolic point
 * is the same relative position on the systolic curve,
 * x = C_sys(S_j + f (S_{j+1} - S_j)), and the displacement is u = x - X
 * (the node itself, not its projection, so that u carries it onto the
 * systolic curve even if it sat slightly off the diastolic one).
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#ifndef FIN_ANNULUS_MAP_H
#define FIN_ANNULUS_MAP_H

#include "curve.h"

#include <stddef.h>

/** Diastolic and systolic curves with their ordered commissure arc lengths. */
typedef struct fin_annulus_pair {
    const fin_curve *diastolic, *systolic;
    const double *s_diastolic, *s_systolic; /**< n commissure arc lengths each, mm, same order */
    size_t n_commissures;
} fin_annulus_pair;

/**
 * Displacement of the point @p x (mm) per the file comment.
 * @param[out] u          3 components, mm
 * @param[out] off_curve  distance of x from the diastolic curve, mm (may be NULL)
 */
void fin_annulus_map_point(const fin_annulus_pair *pair, const double x[3], double u[3],
                           double *off_curve);

/**
 * Check the commissure order on the systolic curve matches the diastolic one
 * (same cyclic order); error otherwise.
 */
int fin_annulus_pair_check(const fin_annulus_pair *pair, const char *where);

/** Height of a closed curve: max - min of the signed distances of its samples from
 * its mean plane (normal = vector area), mm. */
double fin_curve_height(const fin_curve *curve);

#endif /* FIN_ANNULUS_MAP_H */
