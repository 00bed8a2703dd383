/* pressure.h: follower pressure on a bilinear face and its stiffness.
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#ifndef FIN_PRESSURE_H
#define FIN_PRESSURE_H

/**
 * Nodal forces of pressure @p p (MPa) on the current quad face @p x (4 x 3,
 * mm; a triangle as the degenerate quad a b c c), acting along
 * x,xi x x,eta (the face normal of the node order):
 *     f_a = p int N_a (x,xi x x,eta) dxi deta   (N),
 * and their derivative K = df/dx (12 x 12 row-major, not symmetric), both
 * exact for the bilinear face with 2 x 2 Gauss points.  K may be NULL.
 */
void fin_pressure_quad(const double x[12], double p, double f[12], double K[144]);

#endif /* FIN_PRESSURE_H */
