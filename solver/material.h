/* material.h: hyperelastic laws for the leaflets and the shell benchmarks.
 *
 * All laws give W(C), the second Piola-Kirchhoff stress S = 2 dW/dC and the
 * material tangent D = 4 d2W/dC dC, in Voigt notation with the order
 * (11, 22, 33, 12, 23, 13), so that dS = D dE with engineering shears
 * (dE_voigt = (dE11, dE22, dE33, 2 dE12, 2 dE23, 2 dE13)).  D is 6x6 row-major.
 *
 * Models (J = sqrt(det C), I1 = tr C, Ī1 = J^(-2/3) I1):
 *   FIN_MATERIAL_LEE_SACKS (FEBio's coupled isotropic Lee-Sacks)
 *       W = c0 [(I1 - 3)/2 - ln J] + c1/2 (exp(c2 (I1 - 3)^2) - 1) + k/2 (ln J)^2
 *   FIN_MATERIAL_LEE_SACKS_UNCOUPLED (FEBio's "uncoupled isotropic Lee-Sacks")
 *       W = c0/2 (Ī1 - 3) + c1/2 (exp(c2 (Ī1 - 3)^2) - 1) + k/2 (ln J)^2
 *   FIN_MATERIAL_NEO_HOOKEAN (FEBio's coupled form)
 *       W = mu/2 (I1 - 3) - mu ln J + lambda/2 (ln J)^2
 *   FIN_MATERIAL_SVK (St. Venant-Kirchhoff)
 *       W = lambda/2 (tr E)^2 + mu tr(E^2),  E = (C - I)/2
 * The exponential is evaluated overflow-safe: if c2 (I1 - 3)^2 exceeds
 * FIN_MATERIAL_EXP_LIMIT the call fails with FIN_ERR_NUMERIC and a message,
 * instead of returning Inf.  J <= 0 fails the same way.
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#ifndef FIN_MATERIAL_H
#define FIN_MATERIAL_H

#include <stddef.h>

#define FIN_MATERIAL_EXP_LIMIT 300.0

enum fin_material_model {
    FIN_MATERIAL_LEE_SACKS = 0,
    FIN_MATERIAL_LEE_SACKS_UNCOUPLED,
    FIN_MATERIAL_NEO_HOOKEAN,
    FIN_MATERIAL_SVK
};

typedef struct fin_material {
    enum fin_material_model model;
    double c0;      /* MPa (Lee-Sacks) */
    double c1;      /* MPa (Lee-Sacks) */
    double c2;      /* -   (Lee-Sacks) */
    double k;       /* MPa, volumetric penalty (Lee-Sacks) */
    double mu;      /* MPa (neo-Hookean, SVK) */
    double lambda;  /* MPa (neo-Hookean, SVK) */
    double density; /* tonne/mm^3 */
} fin_material;

/** Check parameters (positive moduli, finite values); message into @p why. 0 if fine. */
int fin_material_check(const fin_material *material, char *why, size_t why_size);

/**
 * Evaluate at right Cauchy-Green tensor C (Voigt, C[3..5] = C12, C23, C13,
 * NOT doubled).  Outputs may be NULL when not needed.
 */
int fin_material_evaluate(const fin_material *material, const double C[6], double *W,
                          double S[6], double D[36]);

/**
 * Plane stress (S33 = 0, transverse shears zero): given the in-plane C
 * (C11, C22, C12) solve for C33 by Newton (starting from *C33, or from
 * 1/det if *C33 <= 0) and return the in-plane S (S11, S22, S12) and the
 * condensed tangent D (3x3, engineering shear) = D_aa - D_a3 D_33^-1 D_3a.
 */
int fin_material_evaluate_plane_stress(const fin_material *material, const double C2[3],
                                       double *C33, double *W, double S2[3], double D2[9]);

/** Small-strain Young's modulus and Poisson ratio at C = I (for penalty scales). */
void fin_material_small_strain(const fin_material *material, double *youngs, double *poisson);

#endif /* FIN_MATERIAL_H */
