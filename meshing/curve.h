/* curve.h: smooth curves through clicked control points (annulus, free edge).
 *
 * A curve interpolates its control points with a cubic spline in each
 * coordinate, parametrised by cumulative chord length t (mm): periodic
 * (C2 closed) for closed curves, natural end conditions for open ones.
 * Arc length s(t) = int_0^t |c'(tau)| dtau is tabulated with 5-point
 * Gauss-Legendre quadrature on 16 sub-intervals per knot interval, so that
 * positions can be asked by arc length (s -> t by safeguarded Newton on the
 * table) and points can be projected onto the curve (nearest table sample,
 * then Newton on (c(t)-p).c'(t) = 0 inside the neighbouring sub-intervals).
 *
 * The construction is equivariant under similarity transforms: scaling the
 * control points by a factor scales the chord lengths, the spline and every
 * arc length by it, and rotations and translations commute with it, which
 * the annulus-mapping test relies on.
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#ifndef FIN_CURVE_H
#define FIN_CURVE_H

#include <stddef.h>

typedef struct fin_curve fin_curve;

/**
 * Build a curve through @p n control points (3*n coordinates, mm).
 * @param[in] closed 1 for a closed curve (the first point is not repeated at the end;
 *                   a repeated last point equal to the first is dropped)
 * @param[in] where  name for messages (a file name)
 * Errors: fewer than 3 points, non-finite coordinates, coinciding consecutive points.
 */
int fin_curve_create(const double *points, size_t n, int closed, const char *where, fin_curve **out);
void fin_curve_destroy(fin_curve **curve);

/** 1 if closed. */
int fin_curve_closed(const fin_curve *curve);
/** Total arc length, mm. */
double fin_curve_length(const fin_curve *curve);
/** Number of control points (distinct, for closed curves without the repeat). */
size_t fin_curve_control_count(const fin_curve *curve);
/** Control point @p i (3 values). */
const double *fin_curve_control_point(const fin_curve *curve, size_t i);
/** Arc length of control point @p i from the start, mm. */
double fin_curve_control_arclength(const fin_curve *curve, size_t i);

/**
 * Point (and unit tangent, may be NULL) at arc length @p s from the start (mm).
 * Closed curves wrap s periodically; open ones clamp it to [0, length].
 */
void fin_curve_point_at(const fin_curve *curve, double s, double point[3], double tangent[3]);

/**
 * Closest point of the curve to @p p.
 * @param[out] s        its arc length from the start, mm
 * @param[out] distance |p - c(s)|, mm
 * @param[out] closest  the point (may be NULL)
 */
void fin_curve_project(const fin_curve *curve, const double p[3], double *s, double *distance,
                       double closest[3]);

/**
 * Check that the curve does not cross itself: dense samples projected onto the
 * best-fit plane of the control points, segment-segment crossings of
 * non-adjacent segments.  Error names @p where and the two places (arc lengths).
 */
int fin_curve_check_simple(const fin_curve *curve, const char *where);

/** Centroid of the dense samples (length-weighted), mm. */
void fin_curve_centroid(const fin_curve *curve, double centroid[3]);
/**
 * Vector area 1/2 oint c x dc about the centroid (mm^2) of a closed curve:
 * its direction is the curve's right-hand normal, its norm the projected area.
 * For open curves the chord closing the curve is included.
 */
void fin_curve_vector_area(const fin_curve *curve, double area[3]);

/** Signed arc-length distance from a to b going forward (closed: in [0, length)). */
double fin_curve_forward_distance(const fin_curve *curve, double a, double b);

#endif /* FIN_CURVE_H */
