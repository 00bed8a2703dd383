/* material.c: hyperelastic laws (Lee-Sacks coupled and uncoupled,
 * neo-Hookean, St. Venant-Kirchhoff): energy W, second Piola-Kirchhoff
 * stress S = 2 dW/dC and tangent D = 4 d2W/dC dC, all analytic; plus the
 * plane-stress condensation (S33 = 0) used by membrane/shell checks.
 *
 * Derivation (C symmetric, J = sqrt(det C), I1 = tr C, Ci = C^-1):
 *   dI1/dC = I,   d(ln J)/dC = Ci/2,   dCi_ij/dC_kl = -1/2 (Ci_ik Ci_jl + Ci_il Ci_jk)
 *   =: -ICi_ijkl.  For W = W(I1, ln J) with W1 = dW/dI1, W11 = d2W/dI1^2,
 *   WL = dW/d(ln J), WLL = d2W/d(ln J)^2:
 *       S = 2 W1 I + WL Ci,
 *       D = 2 dS/dC = 4 W11 I(x)I + WLL Ci(x)Ci - 2 WL ICi.
 *   Coupled Lee-Sacks: W1 = c0/2 + c1 c2 (I1-3) e^q, q = c2 (I1-3)^2,
 *       W11 = c1 c2 e^q (1 + 2 q), WL = k ln J - c0, WLL = k.
 *   Neo-Hookean: W1 = mu/2, W11 = 0, WL = lambda ln J - mu, WLL = lambda.
 *   Uncoupled Lee-Sacks: W = Wt(Ib) + k/2 (ln J)^2, Ib = g I1, g = J^(-2/3);
 *       A := dIb/dC = g (I - I1/3 Ci)   (the deviatoric projection of g I),
 *       dA/dC = g [ -1/3 (I(x)Ci + Ci(x)I) + I1/9 Ci(x)Ci + I1/3 ICi ],
 *       S = 2 Wt1 A + k ln J Ci,
 *       D = 4 Wt11 A(x)A + 4 Wt1 dA/dC + k Ci(x)Ci - 2 k ln J ICi,
 *   with Wt1, Wt11 the Lee-Sacks W1, W11 evaluated at Ib instead of I1
 *   (this is the same as FEBio's Dev-projection form, expanded).
 *   SVK: E = (C - I)/2, S = lambda tr(E) I + 2 mu E, D = lambda I(x)I + 2 mu II.
 * Every D is written as a1 I(x)I + a2 Ci(x)Ci + a3 (I(x)Ci + Ci(x)I) + a4 ICi
 * + a5 II and filled in Voigt order (11, 22, 33, 12, 23, 13): the tensor
 * components D_ijkl themselves, so that dS = D dE with engineering shears.
 *
 * The exponential is guarded: q > FIN_MATERIAL_EXP_LIMIT fails with
 * FIN_ERR_NUMERIC (the message gives I1 and q) before exp() is called, and
 * det C <= 0 fails too; results are checked finite before they are returned.
 *
 * Plane stress: Newton on C33 for S33(C33) = 0 with dS33/dC33 = D_3333 / 2,
 * safeguarded by bisection inside the bracket [lo, hi] that the signs of S33
 * give (S33 increases with C33 for these laws); converged when a Newton
 * update is below 1e-12 C33 (that update is still applied, so the result is
 * accurate to ~1e-24 or round-off) or the bracket has shrunk to round-off;
 * at most 50 iterations, then FIN_ERR_CONVERGENCE.  The condensed tangent is
 * D_ab - D_a3 D_3b / D_33 for a, b in (11, 22, 12) (C13 = C23 = 0 held).
 *
 * Small strain (linearization at C = I, D = lambda I(x)I + 2 mu II):
 *   coupled Lee-Sacks   mu = c0, lambda = k + 4 c1 c2 (the exponential term
 *                       has zero slope at I1 = 3 but curvature 4 c1 c2 in tr E,
 *                       since I1 - 3 = 2 tr E),
 *   uncoupled Lee-Sacks mu = c0, bulk modulus = k (lambda = k - 2 c0 / 3),
 *   neo-Hookean, SVK    mu, lambda as given;
 *   E = mu (3 lambda + 2 mu) / (lambda + mu), nu = lambda / (2 (lambda + mu)).
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#include "material.h"

#include "log.h"

#include <float.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

/* Voigt index -> tensor indices. */
static const int voigt_pair[6][2] = {{0, 0}, {1, 1}, {2, 2}, {0, 1}, {1, 2}, {0, 2}};

static const char *model_name(enum fin_material_model model)
{
    switch (model) {
    case FIN_MATERIAL_LEE_SACKS: return "Lee-Sacks";
    case FIN_MATERIAL_LEE_SACKS_UNCOUPLED: return "uncoupled Lee-Sacks";
    case FIN_MATERIAL_NEO_HOOKEAN: return "neo-Hookean";
    case FIN_MATERIAL_SVK: return "St. Venant-Kirchhoff";
    }
    return "unknown";
}

int fin_material_check(const fin_material *material, char *why, size_t why_size)
{
    char dummy[8];
    if (!why || why_size == 0) {
        why = dummy;
        why_size = sizeof dummy;
    }
    why[0] = '\0';
    if (!material) {
        snprintf(why, why_size, "no material");
        return 1;
    }
    const fin_material *m = material;
    if (!(isfinite(m->density) && m->density >= 0.0)) {
        snprintf(why, why_size, "density must be finite and >= 0 (got %g)", m->density);
        return 1;
    }
    switch (m->model) {
    case FIN_MATERIAL_LEE_SACKS:
    case FIN_MATERIAL_LEE_SACKS_UNCOUPLED:
        if (!(isfinite(m->c0) && m->c0 > 0.0)) {
            snprintf(why, why_size, "%s: c0 must be finite and > 0 (got %g MPa)",
                     model_name(m->model), m->c0);
            return 1;
        }
        if (!(isfinite(m->c1) && m->c1 >= 0.0)) {
            snprintf(why, why_size, "%s: c1 must be finite and >= 0 (got %g MPa)",
                     model_name(m->model), m->c1);
            return 1;
        }
        if (!(isfinite(m->c2) && m->c2 >= 0.0)) {
            snprintf(why, why_size, "%s: c2 must be finite and >= 0 (got %g)",
                     model_name(m->model), m->c2);
            return 1;
        }
        if (!(isfinite(m->k) && m->k > 0.0)) {
            snprintf(why, why_size, "%s: k must be finite and > 0 (got %g MPa)",
                     model_name(m->model), m->k);
            return 1;
        }
        return 0;
    case FIN_MATERIAL_NEO_HOOKEAN:
    case FIN_MATERIAL_SVK:
        if (!(isfinite(m->mu) && m->mu > 0.0)) {
            snprintf(why, why_size, "%s: mu must be finite and > 0 (got %g MPa)",
                     model_name(m->model), m->mu);
            return 1;
        }
        if (!(isfinite(m->lambda) && m->lambda >= 0.0)) {
            snprintf(why, why_size, "%s: lambda must be finite and >= 0 (got %g MPa)",
                     model_name(m->model), m->lambda);
            return 1;
        }
        return 0;
    }
    snprintf(why, why_size, "unknown material model %d", (int)m->model);
    return 1;
}

/* Lee-Sacks isotropic part as a function of I (I1 or Ib): the energy
 * c1/2 (e^q - 1) with q = c2 (I - 3)^2, its first and second derivatives.
 * Fails (before exp is called) when q exceeds the limit. */
static int lee_sacks_exp(const fin_material *m, double I, const char *name, double *w,
                         double *w1, double *w11)
{
    *w = 0.0;
    *w1 = 0.0;
    *w11 = 0.0;
    if (m->c1 == 0.0)
        return FIN_OK;
    double d = I - 3.0, q = m->c2 * d * d;
    if (!(q <= FIN_MATERIAL_EXP_LIMIT))
        return fin_error(FIN_ERR_NUMERIC,
                         "%s: exponential overflow: %s = %.9g gives c2 (%s - 3)^2 = %.6g > %g",
                         model_name(m->model), name, I, name, q, FIN_MATERIAL_EXP_LIMIT);
    double e = exp(q);
    *w = 0.5 * m->c1 * expm1(q);
    *w1 = m->c1 * m->c2 * d * e;
    *w11 = m->c1 * m->c2 * e * (1.0 + 2.0 * q);
    return FIN_OK;
}

/* Fill D (Voigt) from the tensor coefficients (see the file header). */
static void fill_tangent(double D[36], const double Ci[3][3], double a1, double a2, double a3,
                         double a4, double a5)
{
    for (int a = 0; a < 6; a++) {
        int i = voigt_pair[a][0], j = voigt_pair[a][1];
        double dij = i == j ? 1.0 : 0.0;
        for (int b = 0; b < 6; b++) {
            int k = voigt_pair[b][0], l = voigt_pair[b][1];
            double dkl = k == l ? 1.0 : 0.0;
            double ii = 0.5 * ((i == k && j == l ? 1.0 : 0.0) + (i == l && j == k ? 1.0 : 0.0));
            double ici = 0.5 * (Ci[i][k] * Ci[j][l] + Ci[i][l] * Ci[j][k]);
            D[6 * a + b] = a1 * dij * dkl + a2 * Ci[i][j] * Ci[k][l] +
                           a3 * (dij * Ci[k][l] + Ci[i][j] * dkl) + a4 * ici + a5 * ii;
        }
    }
}

int fin_material_evaluate(const fin_material *material, const double C[6], double *W,
                          double S[6], double D[36])
{
    const fin_material *m = material;
    for (int a = 0; a < 6; a++)
        if (!isfinite(C[a]))
            return fin_error(FIN_ERR_NUMERIC, "%s: right Cauchy-Green tensor component %d is %g",
                             model_name(m->model), a, C[a]);
    double c[3][3] = {{C[0], C[3], C[5]}, {C[3], C[1], C[4]}, {C[5], C[4], C[2]}};
    double cof[3][3];
    cof[0][0] = c[1][1] * c[2][2] - c[1][2] * c[2][1];
    cof[0][1] = c[1][2] * c[2][0] - c[1][0] * c[2][2];
    cof[0][2] = c[1][0] * c[2][1] - c[1][1] * c[2][0];
    cof[1][1] = c[0][0] * c[2][2] - c[0][2] * c[2][0];
    cof[1][2] = c[0][1] * c[2][0] - c[0][0] * c[2][1];
    cof[2][2] = c[0][0] * c[1][1] - c[0][1] * c[1][0];
    cof[1][0] = cof[0][1];
    cof[2][0] = cof[0][2];
    cof[2][1] = cof[1][2];
    double det = c[0][0] * cof[0][0] + c[0][1] * cof[0][1] + c[0][2] * cof[0][2];
    double I1 = C[0] + C[1] + C[2];
    if (!(det > 0.0))
        return fin_error(FIN_ERR_NUMERIC, "%s: det C = %.6g <= 0 (inverted or degenerate element)",
                         model_name(m->model), det);
    double Ci[3][3];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            Ci[i][j] = cof[i][j] / det;
    double lnJ = 0.5 * log(det);

    double w = 0.0, s1 = 0.0, s2 = 0.0, s3 = 0.0; /* S = s1 I + s2 Ci + s3 C */
    double a1 = 0.0, a2 = 0.0, a3 = 0.0, a4 = 0.0, a5 = 0.0;
    switch (m->model) {
    case FIN_MATERIAL_LEE_SACKS: {
        double we, we1, we11;
        FIN_CALL(lee_sacks_exp(m, I1, "I1", &we, &we1, &we11));
        double W1 = 0.5 * m->c0 + we1, WL = m->k * lnJ - m->c0;
        w = m->c0 * (0.5 * (I1 - 3.0) - lnJ) + we + 0.5 * m->k * lnJ * lnJ;
        s1 = 2.0 * W1;
        s2 = WL;
        a1 = 4.0 * we11;
        a2 = m->k;
        a4 = -2.0 * WL;
        break;
    }
    case FIN_MATERIAL_LEE_SACKS_UNCOUPLED: {
        double g = exp(-2.0 / 3.0 * lnJ), Ib = g * I1;
        double we, we1, we11;
        FIN_CALL(lee_sacks_exp(m, Ib, "isochoric I1", &we, &we1, &we11));
        double W1 = 0.5 * m->c0 + we1, W11 = we11;
        w = 0.5 * m->c0 * (Ib - 3.0) + we + 0.5 * m->k * lnJ * lnJ;
        s1 = 2.0 * W1 * g;
        s2 = -2.0 / 3.0 * W1 * g * I1 + m->k * lnJ;
        double g2 = g * g;
        a1 = 4.0 * W11 * g2;
        a2 = 4.0 * W11 * g2 * I1 * I1 / 9.0 + 4.0 * W1 * g * I1 / 9.0 + m->k;
        a3 = -4.0 * W11 * g2 * I1 / 3.0 - 4.0 * W1 * g / 3.0;
        a4 = 4.0 * W1 * g * I1 / 3.0 - 2.0 * m->k * lnJ;
        break;
    }
    case FIN_MATERIAL_NEO_HOOKEAN: {
        double WL = m->lambda * lnJ - m->mu;
        w = 0.5 * m->mu * (I1 - 3.0) - m->mu * lnJ + 0.5 * m->lambda * lnJ * lnJ;
        s1 = m->mu;
        s2 = WL;
        a2 = m->lambda;
        a4 = -2.0 * WL;
        break;
    }
    case FIN_MATERIAL_SVK: {
        /* tr E = (I1 - 3)/2, tr E^2 = (tr C^2 - 2 I1 + 3)/4 */
        double trE = 0.5 * (I1 - 3.0);
        double trC2 = 0.0;
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++)
                trC2 += c[i][j] * c[i][j];
        double trE2 = 0.25 * (trC2 - 2.0 * I1 + 3.0);
        w = 0.5 * m->lambda * trE * trE + m->mu * trE2;
        s1 = m->lambda * trE - m->mu;
        s3 = m->mu;
        a1 = m->lambda;
        a5 = 2.0 * m->mu;
        break;
    }
    default:
        return fin_error(FIN_ERR_INPUT, "unknown material model %d", (int)m->model);
    }

    int finite = isfinite(w);
    if (S)
        for (int a = 0; a < 6; a++) {
            int i = voigt_pair[a][0], j = voigt_pair[a][1];
            S[a] = (i == j ? s1 : 0.0) + s2 * Ci[i][j] + s3 * c[i][j];
            finite = finite && isfinite(S[a]);
        }
    if (D) {
        fill_tangent(D, Ci, a1, a2, a3, a4, a5);
        for (int a = 0; a < 36; a++)
            finite = finite && isfinite(D[a]);
    }
    if (!finite)
        return fin_error(FIN_ERR_NUMERIC, "%s: stress or tangent not finite at I1 = %.9g, J = %.9g",
                         model_name(m->model), I1, sqrt(det));
    if (W)
        *W = w;
    return FIN_OK;
}

int fin_material_evaluate_plane_stress(const fin_material *material, const double C2[3],
                                       double *C33, double *W, double S2[3], double D2[9])
{
    static const int in_plane[3] = {0, 1, 3};
    const int max_iterations = 50;
    const double tolerance = 1e-12;
    double det2 = C2[0] * C2[1] - C2[2] * C2[2];
    if (!(det2 > 0.0) || !isfinite(det2))
        return fin_error(FIN_ERR_NUMERIC,
                         "%s: plane stress: in-plane det C = %.6g <= 0 (C11 %g, C22 %g, C12 %g)",
                         model_name(material->model), det2, C2[0], C2[1], C2[2]);
    double x = (C33 && *C33 > 0.0 && isfinite(*C33)) ? *C33 : 1.0 / det2;
    double lo = 0.0, hi = HUGE_VAL;
    double C[6] = {C2[0], C2[1], x, C2[2], 0.0, 0.0};
    double S[6], D[36];
    int converged = 0, iteration;
    for (iteration = 0; iteration < max_iterations && !converged; iteration++) {
        C[2] = x;
        FIN_CALL(fin_material_evaluate(material, C, NULL, S, D));
        double r = S[2];
        if (r == 0.0) {
            converged = 1;
            break;
        }
        if (r < 0.0)
            lo = x;
        else
            hi = x;
        double slope = 0.5 * D[14];
        double next = slope > 0.0 ? x - r / slope : -1.0; /* -1: outside, bisect */
        int newton = next >= lo && next <= hi && next > 0.0;
        if (!newton)
            next = isfinite(hi) ? 0.5 * (lo + hi) : 2.0 * x;
        /* a small Newton step (quadratic convergence), or a bracket at round-off */
        if ((newton && fabs(next - x) <= tolerance * x) || hi - lo <= 4.0 * DBL_EPSILON * x)
            converged = 1;
        x = next;
    }
    if (!converged)
        return fin_error(FIN_ERR_CONVERGENCE,
                         "%s: plane stress: S33 = 0 not reached in %d iterations "
                         "(C11 %g, C22 %g, C12 %g, last C33 %g, S33 %g MPa)",
                         model_name(material->model), max_iterations, C2[0], C2[1], C2[2], x,
                         S[2]);
    C[2] = x;
    FIN_CALL(fin_material_evaluate(material, C, W, S, D));
    if (!(D[14] > 0.0))
        return fin_error(FIN_ERR_NUMERIC, "%s: plane stress: D3333 = %g <= 0 at C33 = %g",
                         model_name(material->model), D[14], x);
    if (C33)
        *C33 = x;
    if (S2)
        for (int a = 0; a < 3; a++)
            S2[a] = S[in_plane[a]];
    if (D2)
        for (int a = 0; a < 3; a++)
            for (int b = 0; b < 3; b++) {
                int ia = in_plane[a], ib = in_plane[b];
                D2[3 * a + b] = D[6 * ia + ib] - D[6 * ia + 2] * D[12 + ib] / D[14];
            }
    return FIN_OK;
}

void fin_material_small_strain(const fin_material *material, double *youngs, double *poisson)
{
    const fin_material *m = material;
    double mu = 0.0, lambda = 0.0;
    switch (m->model) {
    case FIN_MATERIAL_LEE_SACKS:
        mu = m->c0;
        lambda = m->k + 4.0 * m->c1 * m->c2;
        break;
    case FIN_MATERIAL_LEE_SACKS_UNCOUPLED:
        mu = m->c0;
        lambda = m->k - 2.0 / 3.0 * m->c0;
        break;
    case FIN_MATERIAL_NEO_HOOKEAN:
    case FIN_MATERIAL_SVK:
        mu = m->mu;
        lambda = m->lambda;
        break;
    }
    double E = 0.0, nu = 0.0;
    if (lambda + mu != 0.0) {
        E = mu * (3.0 * lambda + 2.0 * mu) / (lambda + mu);
        nu = lambda / (2.0 * (lambda + mu));
    }
    if (youngs)
        *youngs = E;
    if (poisson)
        *poisson = nu;
}
