/* shell.h: the 4-node finite-strain shell element (7-parameter director shell).
 *
 * Position through the thickness: x(xi, eta, zeta) = x_n(xi, eta) +
 * (zeta - zeta0) (h/2) d(xi, eta), zeta in [-1, 1], with the nodal surface
 * x_n (mid-surface for zeta0 = 0, the face on the director side for
 * zeta0 = +1, as FEBio places its shell nodes) and an extensible director d
 * (reference: the unit nodal normal D).  Six dofs per node: displacement u
 * (mm) and director update w = d - D (-).  See shell.c for the strains, the
 * locking cures (ANS shear, ANS thickness strain, one EAS thickness mode) and
 * the references.
 *
 * Element dof order (24 values): u_1, u_2, u_3, u_4, w_1, w_2, w_3, w_4
 * (3 components each).  A triangle is the degenerate quad (a, b, c, c).
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#ifndef FIN_SHELL_H
#define FIN_SHELL_H

/**
 * A 3D hyperelastic law: energy W (MPa), S (Voigt 11,22,33,12,23,13) and
 * D (6x6, engineering shears) from C (Voigt, C12 etc. not doubled); outputs
 * may be NULL.  Returns FIN_OK or a failure status (inverted material).
 */
typedef int (*fin_shell_material_fn)(const void *context, const double C[6], double *W,
                                     double S[6], double D[36]);

/** Section of an element set. */
typedef struct fin_shell_section {
    double thickness;               /* mm */
    double node_offset;             /* zeta0: 0 mid-surface, +1 director-side face, -1 other face */
    int thickness_points;           /* Gauss points through the thickness (2 or 3) */
    fin_shell_material_fn material; /* the 3D law */
    const void *material_context;   /* passed to material */
} fin_shell_section;

/** Outputs of one element evaluation besides energy, forces and tangent. */
typedef struct fin_shell_info {
    double min_jacobian_ratio; /* min over Gauss points of det(F) = det(g)/det(G) (-) */
    int eas_iterations;        /* local Newton iterations for the EAS parameter */
} fin_shell_info;

/**
 * Evaluate one quad.
 * @param[in]     section   thickness, offset, integration, material
 * @param[in]     X         reference nodal points (4 x 3, mm)
 * @param[in]     D         reference nodal directors (4 x 3, unit)
 * @param[in]     q         element dofs (24: u then w, see above)
 * @param[in,out] alpha     EAS parameter: start value in, condensed value out
 * @param[out]    energy    stored energy (N mm), may be NULL
 * @param[out]    f         internal force dPi/dq (24), may be NULL
 * @param[out]    K         condensed tangent d2Pi/dq2 (24 x 24 row-major), may be NULL
 * @param[out]    info      may be NULL
 * The EAS parameter is solved to convergence for the given q, so f and K are
 * the exact first and second derivatives of the condensed energy.
 * Returns FIN_ERR_NUMERIC (no message: the caller decides) when the
 * material fails or the element is inverted.
 */
int fin_shell_quad_evaluate(const fin_shell_section *section, const double X[12],
                            const double D[12], const double q[24], double *alpha,
                            double *energy, double f[24], double K[576], fin_shell_info *info);

#endif /* FIN_SHELL_H */
