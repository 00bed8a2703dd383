/* test_material.c: the hyperelastic laws of solver/material.c.
 *
 * Checks: S against central finite differences of W and D against finite
 * differences of S on random C = F^T F (F = I + 0.3 random, det F > 0) for
 * every model with parameters from the paper's ranges (c0 10-250 kPa,
 * c1 600-4000 kPa, c2 0.1-0.5, k/c0 = 100 and 10^4); major symmetry of D;
 * zero stress at C = I; the plane-stress condensation (S33 = 0 and its
 * condensed tangent against finite differences); homogeneous uniaxial and
 * equibiaxial stretch of a Lee-Sacks sheet against (1) the exact
 * compressible solution, solved here independently as a scalar equation by
 * bisection, and (2) the incompressible closed forms
 *     uniaxial    sigma = 2 W1 (l^2 - 1/l),     I1 = l^2 + 2/l
 *     equibiaxial sigma = 2 W1 (l^2 - l^-4),    I1 = 2 l^2 + l^-4
 *     W1 = c0/2 + c1 c2 (I1 - 3) exp(c2 (I1 - 3)^2)
 * reached by Richardson extrapolation in 1/k (the compressible stress is
 * sigma_inc + a/k + O(1/k^2)); and the clean failures (exponential overflow,
 * det C <= 0, bad parameters).
 */
#include "log.h"
#include "material.h"
#include "test.h"

#include <stdlib.h>
#include <string.h>

/* --- helpers ------------------------------------------------------------- */

static unsigned long long rng_state = 88172645463325252ULL;
static double uniform(void) /* in [-1, 1) */
{
    rng_state ^= rng_state << 13;
    rng_state ^= rng_state >> 7;
    rng_state ^= rng_state << 17;
    return (double)(rng_state >> 11) / 9007199254740992.0 * 2.0 - 1.0;
}

/* Random C = F^T F in Voigt order, F = I + 0.3 * uniform, det F > 0. */
static void random_C(double C[6])
{
    double F[3][3], det;
    do {
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++)
                F[i][j] = (i == j ? 1.0 : 0.0) + 0.3 * uniform();
        det = F[0][0] * (F[1][1] * F[2][2] - F[1][2] * F[2][1]) -
              F[0][1] * (F[1][0] * F[2][2] - F[1][2] * F[2][0]) +
              F[0][2] * (F[1][0] * F[2][1] - F[1][1] * F[2][0]);
    } while (det < 0.2);
    double c[3][3] = {{0}};
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            for (int k = 0; k < 3; k++)
                c[i][j] += F[k][i] * F[k][j];
    C[0] = c[0][0];
    C[1] = c[1][1];
    C[2] = c[2][2];
    C[3] = c[0][1];
    C[4] = c[1][2];
    C[5] = c[0][2];
}

static fin_material lee_sacks(enum fin_material_model model, double c0, double c1, double c2,
                              double k_over_c0)
{
    fin_material m;
    memset(&m, 0, sizeof m);
    m.model = model;
    m.c0 = c0;
    m.c1 = c1;
    m.c2 = c2;
    m.k = k_over_c0 * c0;
    return m;
}

static fin_material lame(enum fin_material_model model, double youngs, double poisson)
{
    fin_material m;
    memset(&m, 0, sizeof m);
    m.model = model;
    m.mu = youngs / (2.0 * (1.0 + poisson));
    m.lambda = youngs * poisson / ((1.0 + poisson) * (1.0 - 2.0 * poisson));
    return m;
}

/* The parameter sets every generic check runs over. */
static int material_set(int index, fin_material *m)
{
    switch (index) {
    case 0: *m = lee_sacks(FIN_MATERIAL_LEE_SACKS, 0.01, 0.6, 0.1, 100.0); return 1;
    case 1: *m = lee_sacks(FIN_MATERIAL_LEE_SACKS, 0.1, 2.0, 0.3, 100.0); return 1;
    case 2: *m = lee_sacks(FIN_MATERIAL_LEE_SACKS, 0.25, 4.0, 0.5, 1e4); return 1;
    case 3: *m = lee_sacks(FIN_MATERIAL_LEE_SACKS_UNCOUPLED, 0.01, 0.6, 0.1, 100.0); return 1;
    case 4: *m = lee_sacks(FIN_MATERIAL_LEE_SACKS_UNCOUPLED, 0.1, 2.0, 0.3, 1e4); return 1;
    case 5: *m = lee_sacks(FIN_MATERIAL_LEE_SACKS_UNCOUPLED, 0.25, 4.0, 0.5, 100.0); return 1;
    case 6: *m = lame(FIN_MATERIAL_NEO_HOOKEAN, 1.0, 0.49); return 1;
    case 7: *m = lame(FIN_MATERIAL_NEO_HOOKEAN, 1.0, 0.3); return 1;
    case 8: *m = lame(FIN_MATERIAL_SVK, 1.2e6, 0.0); return 1;
    case 9: *m = lame(FIN_MATERIAL_SVK, 10.5e6, 0.3125); return 1;
    default: return 0;
    }
}

static double max_abs(const double *a, int n)
{
    double m = 0.0;
    for (int i = 0; i < n; i++)
        m = fmax(m, fabs(a[i]));
    return m;
}

/* --- tests --------------------------------------------------------------- */

/* S = 2 dW/dC: for a diagonal Voigt entry S_a = 2 dW/dC_a; an off-diagonal
 * Voigt entry C_a stands for C_ij and C_ji, so dW/dC_a = 2 dW/dC_ij = S_a.
 * D = 2 dS/dC likewise: D_ab = 2 dS_a/dC_b (b < 3), dS_a/dC_b (b >= 3). */
static void test_stress_and_tangent_finite_differences(void)
{
    fin_material m;
    for (int set = 0; material_set(set, &m); set++) {
        for (int sample = 0; sample < 20; sample++) {
            double C[6], W, S[6], D[36];
            random_C(C);
            TEST_OK(fin_material_evaluate(&m, C, &W, S, D));
            double S_fd[6], D_fd[36];
            const double h = 1e-6;
            for (int b = 0; b < 6; b++) {
                double Cp[6], Cm[6], Wp, Wm, Sp[6], Sm[6];
                memcpy(Cp, C, sizeof Cp);
                memcpy(Cm, C, sizeof Cm);
                Cp[b] += h;
                Cm[b] -= h;
                TEST_OK(fin_material_evaluate(&m, Cp, &Wp, Sp, NULL));
                TEST_OK(fin_material_evaluate(&m, Cm, &Wm, Sm, NULL));
                double factor = b < 3 ? 2.0 : 1.0;
                S_fd[b] = factor * (Wp - Wm) / (2.0 * h);
                for (int a = 0; a < 6; a++)
                    D_fd[6 * a + b] = factor * (Sp[a] - Sm[a]) / (2.0 * h);
            }
            double s_scale = max_abs(S, 6), d_scale = max_abs(D, 36);
            for (int a = 0; a < 6; a++)
                TEST_CLOSE(S_fd[a], S[a], 1e-6 * s_scale, 0.0,
                           "central differences of W, h = 1e-6: truncation ~1e-12, round-off "
                           "~1e-10 relative to max|S|");
            for (int a = 0; a < 36; a++)
                TEST_CLOSE(D_fd[a], D[a], 1e-6 * d_scale, 0.0,
                           "central differences of S, h = 1e-6, relative to max|D|");
        }
    }
}

static void test_tangent_major_symmetry(void)
{
    fin_material m;
    for (int set = 0; material_set(set, &m); set++)
        for (int sample = 0; sample < 10; sample++) {
            double C[6], D[36];
            random_C(C);
            TEST_OK(fin_material_evaluate(&m, C, NULL, NULL, D));
            double scale = max_abs(D, 36);
            for (int a = 0; a < 6; a++)
                for (int b = 0; b < a; b++)
                    TEST_CLOSE(D[6 * a + b], D[6 * b + a], 1e-12 * scale, 0.0,
                               "D = 4 d2W/dCdC is symmetric; only round-off differs");
        }
}

static void test_stress_free_reference(void)
{
    fin_material m;
    const double I[6] = {1, 1, 1, 0, 0, 0};
    for (int set = 0; material_set(set, &m); set++) {
        double W, S[6], D[36];
        TEST_OK(fin_material_evaluate(&m, I, &W, S, D));
        double scale = max_abs(D, 36);
        TEST_CLOSE(W, 0.0, 1e-14 * scale, 0.0, "W(I) = 0 exactly up to round-off");
        for (int a = 0; a < 6; a++)
            TEST_CLOSE(S[a], 0.0, 1e-14 * scale, 0.0, "S(I) = 0 up to round-off");
    }
}

/* The small-strain moduli agree with D at C = I: D = lambda I(x)I + 2 mu II. */
static void test_small_strain_moduli(void)
{
    fin_material m;
    const double I[6] = {1, 1, 1, 0, 0, 0};
    for (int set = 0; material_set(set, &m); set++) {
        double D[36], E, nu;
        TEST_OK(fin_material_evaluate(&m, I, NULL, NULL, D));
        fin_material_small_strain(&m, &E, &nu);
        double mu = D[6 * 3 + 3], lambda = D[1];
        TEST_CLOSE(D[0], lambda + 2.0 * mu, 0.0, 1e-13, "isotropic tangent at I");
        TEST_CLOSE(E, mu * (3 * lambda + 2 * mu) / (lambda + mu), 0.0, 1e-12,
                   "E from the tangent at C = I");
        TEST_CLOSE(nu, lambda / (2 * (lambda + mu)), 1e-14, 1e-12, "nu from the tangent at C = I");
    }
    /* coupled Lee-Sacks: mu = c0, lambda = k + 4 c1 c2 (written out by hand) */
    m = lee_sacks(FIN_MATERIAL_LEE_SACKS, 0.1, 2.0, 0.3, 100.0);
    double E, nu;
    fin_material_small_strain(&m, &E, &nu);
    double mu = 0.1, lambda = 10.0 + 2.4;
    TEST_CLOSE(E, mu * (3 * lambda + 2 * mu) / (lambda + mu), 0.0, 1e-14, "closed form");
}

static void test_plane_stress(void)
{
    fin_material m;
    for (int set = 0; material_set(set, &m); set++) {
        if (m.model == FIN_MATERIAL_SVK)
            continue; /* SVK: large random in-plane stretch may need C33 <= 0 */
        for (int sample = 0; sample < 10; sample++) {
            double C[6];
            random_C(C);
            double C2[3] = {C[0], C[1], C[3]}, C33 = 0.0, S2[3], D2[9], W;
            TEST_OK(fin_material_evaluate_plane_stress(&m, C2, &C33, &W, S2, D2));
            double Cf[6] = {C2[0], C2[1], C33, C2[2], 0, 0}, S[6], D[36];
            TEST_OK(fin_material_evaluate(&m, Cf, NULL, S, D));
            TEST_CLOSE(S[2], 0.0, 1e-10 * max_abs(S, 6) + 1e-14 * max_abs(D, 36), 0.0,
                       "S33 = 0 after Newton to a relative C33 update of 1e-12");
            /* fourth-order central differences, h = 1e-4: the plane-stress S carries
             * round-off ~ k eps (k up to 10^4 c0), too much for h = 1e-6 */
            double D2_fd[9] = {0};
            const double h = 1e-4, weight[4] = {-1.0, 8.0, -8.0, 1.0}, offset[4] = {2, 1, -1, -2};
            for (int b = 0; b < 3; b++)
                for (int q = 0; q < 4; q++) {
                    double Cq[3], Sq[3], c33 = C33;
                    memcpy(Cq, C2, sizeof Cq);
                    Cq[b] += offset[q] * h;
                    TEST_OK(fin_material_evaluate_plane_stress(&m, Cq, &c33, NULL, Sq, NULL));
                    for (int a = 0; a < 3; a++)
                        D2_fd[3 * a + b] += (b < 2 ? 2.0 : 1.0) * weight[q] * Sq[a] / (12.0 * h);
                }
            double scale = max_abs(D2, 9);
            for (int a = 0; a < 9; a++)
                TEST_CLOSE(D2_fd[a], D2[a], 1e-6 * scale, 0.0,
                           "condensed tangent vs central differences of the plane-stress S");
        }
    }
    /* SVK: exact C33 for a mild stretch, E33 = -lambda (E11 + E22) / (lambda + 2 mu) */
    m = lame(FIN_MATERIAL_SVK, 1.0, 0.3);
    double C2[3] = {1.2, 0.9, 0.05}, C33 = 0.0, S2[3];
    TEST_OK(fin_material_evaluate_plane_stress(&m, C2, &C33, NULL, S2, NULL));
    double E33 = -m.lambda * (0.5 * (C2[0] - 1) + 0.5 * (C2[1] - 1)) / (m.lambda + 2 * m.mu);
    TEST_CLOSE(C33, 1.0 + 2.0 * E33, 0.0, 1e-13, "linear S33(C33) for SVK");
    /* degenerate in-plane C fails cleanly */
    double bad[3] = {1.0, 1.0, 1.0};
    fin_log_capture(1);
    int status = fin_material_evaluate_plane_stress(&m, bad, &C33, NULL, S2, NULL);
    fin_log_capture(0);
    TEST_CHECK(status == FIN_ERR_NUMERIC, "det C2 = 0 gives FIN_ERR_NUMERIC, got %d", status);
}

/* Independent reference: coupled Lee-Sacks, S = 2 W1 I + (k ln J - c0) C^-1
 * on diagonal C (the formula, written again here). */
static double ls_W1(const fin_material *m, double I1)
{
    double d = I1 - 3.0;
    return 0.5 * m->c0 + m->c1 * m->c2 * d * exp(m->c2 * d * d);
}

/* Transverse stress S_tt for C = diag(a, t, t) (uniaxial) or diag(a, a, t). */
static double transverse_stress(const fin_material *m, double l, double t, int equibiaxial)
{
    double I1, lnJ;
    if (equibiaxial) {
        I1 = 2.0 * l * l + t;
        lnJ = log(l * l * sqrt(t));
    } else {
        I1 = l * l + 2.0 * t;
        lnJ = log(l * t);
    }
    return 2.0 * ls_W1(m, I1) + (m->k * lnJ - m->c0) / t;
}

/* Exact compressible Cauchy stress sigma11 by bisection on the transverse C. */
static double exact_compressible_sigma(const fin_material *m, double l, int equibiaxial)
{
    double lo = 1e-6, hi = 4.0;
    for (int it = 0; it < 200; it++) {
        double mid = 0.5 * (lo + hi);
        if (transverse_stress(m, l, mid, equibiaxial) < 0.0)
            lo = mid;
        else
            hi = mid;
    }
    double t = 0.5 * (lo + hi), I1, J;
    if (equibiaxial) {
        I1 = 2.0 * l * l + t;
        J = l * l * sqrt(t);
    } else {
        I1 = l * l + 2.0 * t;
        J = l * t;
    }
    double S11 = 2.0 * ls_W1(m, I1) + (m->k * log(J) - m->c0) / (l * l);
    return l * l * S11 / J;
}

static double closed_form_sigma(const fin_material *m, double l, int equibiaxial)
{
    if (equibiaxial)
        return 2.0 * ls_W1(m, 2 * l * l + pow(l, -4)) * (l * l - pow(l, -4));
    return 2.0 * ls_W1(m, l * l + 2.0 / l) * (l * l - 1.0 / l);
}

/* sigma11 through fin_material_evaluate_plane_stress: equibiaxial directly;
 * uniaxial with an outer Newton on C22 for S22 = 0 using the condensed tangent. */
static int plane_stress_sigma(const fin_material *m, double l, int equibiaxial, double *sigma)
{
    double C2[3] = {l * l, equibiaxial ? l * l : 1.0 / l, 0.0}, C33 = 0.0, S2[3], D2[9];
    FIN_CALL(fin_material_evaluate_plane_stress(m, C2, &C33, NULL, S2, D2));
    for (int it = 0; !equibiaxial && it < 50; it++) {
        double step = S2[1] / (0.5 * D2[4]);
        C2[1] -= step;
        FIN_CALL(fin_material_evaluate_plane_stress(m, C2, &C33, NULL, S2, D2));
        if (fabs(step) <= 1e-15 * C2[1])
            break;
    }
    double J = sqrt(C2[0] * C2[1] * C33);
    *sigma = C2[0] * S2[0] / J;
    return FIN_OK;
}

static void test_homogeneous_stretch(void)
{
    const double stretches[] = {1.05, 1.1, 1.2, 1.3, 1.5};
    for (int equi = 0; equi < 2; equi++)
        for (size_t i = 0; i < sizeof stretches / sizeof stretches[0]; i++) {
            double l = stretches[i];
            /* (1) exact compressible solution, k/c0 = 100 and 10^4 */
            const double ratios[] = {100.0, 1e4};
            for (int r = 0; r < 2; r++) {
                fin_material m = lee_sacks(FIN_MATERIAL_LEE_SACKS, 0.1, 2.0, 0.3, ratios[r]);
                double sigma;
                TEST_OK(plane_stress_sigma(&m, l, equi, &sigma));
                TEST_CLOSE(sigma, exact_compressible_sigma(&m, l, equi), 0.0, 1e-10,
                           "same compressible problem solved by bisection; both to round-off");
            }
            /* (2) incompressible closed form: error ~ a/k; Richardson in 1/k */
            for (int model = 0; model < 2; model++) {
                enum fin_material_model kind =
                    model ? FIN_MATERIAL_LEE_SACKS_UNCOUPLED : FIN_MATERIAL_LEE_SACKS;
                fin_material m = lee_sacks(kind, 0.1, 2.0, 0.3, 1.0);
                double expected = closed_form_sigma(&m, l, equi), error[3];
                for (int e = 0; e < 3; e++) {
                    m.k = m.c0 * pow(10.0, 4 + e); /* 1e4, 1e5, 1e6 */
                    double sigma;
                    TEST_OK(plane_stress_sigma(&m, l, equi, &sigma));
                    error[e] = fabs(sigma - expected) / expected;
                }
                /* first-order convergence in 1/k: each decade divides the error by ~10 */
                TEST_CHECK(error[1] < 0.12 * error[0] && error[1] > 0.08 * error[0] &&
                               error[2] < 0.12 * error[1] && error[2] > 0.08 * error[1],
                           "compressibility error not ~ 1/k: %g %g %g (model %d, l %g, equi %d)",
                           error[0], error[1], error[2], model, l, equi);
                /* Richardson in h = c0/k over k/c0 = 1e5 * (1, 2, 4, 8): sigma = s_inc + a h
                 * + b h^2 + c h^3 + O(h^4); each pass of T <- (2^p T(h/2) - T(h)) / (2^p - 1)
                 * removes one power.  The expansion's scale is the tangent stiffness / k,
                 * which reaches 4e-3 for the stiffest case (equibiaxial 1.5, sigma 10 MPa). */
                double t[4];
                for (int e = 0; e < 4; e++) {
                    m.k = m.c0 * 1e5 * (double)(1 << e);
                    TEST_OK(plane_stress_sigma(&m, l, equi, &t[e]));
                }
                for (int p = 1; p <= 3; p++)
                    for (int e = 0; e + p < 4; e++)
                        t[e] = (ldexp(t[e + 1], p) - t[e]) / (ldexp(1.0, p) - 1.0);
                if (getenv("SHOW_RICHARDSON"))
                    printf("model %d equi %d l %g rel err %.3g\n", model, equi, l,
                           (t[0] - expected) / expected);
                TEST_CLOSE(t[0], expected, 0.0, 1e-8,
                           "Richardson in c0/k leaves O((4e-3)^4) ~ 1e-10 plus round-off "
                           "~ 10 k eps / sigma ~ 1e-9");
            }
        }
}

static void test_failures(void)
{
    fin_material m = lee_sacks(FIN_MATERIAL_LEE_SACKS, 0.1, 2.0, 5.0, 100.0);
    double C[6] = {9.0, 9.0, 1.0 / 81.0, 0, 0, 0}, W = -7.0, S[6], D[36];
    fin_log_capture(1);
    int status = fin_material_evaluate(&m, C, &W, S, D);
    fin_log_capture(0);
    TEST_CHECK(status == FIN_ERR_NUMERIC, "overflow gives FIN_ERR_NUMERIC, got %d", status);
    TEST_CHECK(strstr(fin_last_error(), "exponential") && strstr(fin_last_error(), "I1 = 18.0"),
               "message names the exponential and I1: %s", fin_last_error());
    TEST_CHECK(W == -7.0, "W left untouched on failure");
    m.model = FIN_MATERIAL_LEE_SACKS_UNCOUPLED;
    fin_log_capture(1);
    status = fin_material_evaluate(&m, C, &W, S, D);
    fin_log_capture(0);
    TEST_CHECK(status == FIN_ERR_NUMERIC && strstr(fin_last_error(), "isochoric I1 = "),
               "uncoupled overflow gives FIN_ERR_NUMERIC, got %d: %s", status, fin_last_error());
    /* just below the limit is fine and finite */
    m.model = FIN_MATERIAL_LEE_SACKS;
    double d = sqrt(0.999 * FIN_MATERIAL_EXP_LIMIT / m.c2);
    double Cok[6] = {1.0 + d, 1.0, 1.0, 0, 0, 0};
    TEST_OK(fin_material_evaluate(&m, Cok, &W, S, D));
    TEST_CHECK(isfinite(W) && isfinite(max_abs(D, 36)), "finite below the limit");
    /* det C <= 0 */
    double Cneg[6] = {1.0, 1.0, 1.0, 1.2, 0, 0};
    fin_material models[4] = {m, m, lame(FIN_MATERIAL_NEO_HOOKEAN, 1, 0.3),
                              lame(FIN_MATERIAL_SVK, 1, 0.3)};
    models[1].model = FIN_MATERIAL_LEE_SACKS_UNCOUPLED;
    for (int i = 0; i < 4; i++) {
        fin_log_capture(1);
        status = fin_material_evaluate(&models[i], Cneg, &W, S, D);
        fin_log_capture(0);
        TEST_CHECK(status == FIN_ERR_NUMERIC && strstr(fin_last_error(), "det C"),
                   "det C < 0 fails (model %d): %d %s", i, status, fin_last_error());
    }
    double Cnan[6] = {1.0, NAN, 1.0, 0, 0, 0};
    fin_log_capture(1);
    status = fin_material_evaluate(&models[2], Cnan, &W, S, D);
    fin_log_capture(0);
    TEST_CHECK(status == FIN_ERR_NUMERIC, "NaN in C fails, got %d", status);
}

static void test_parameter_check(void)
{
    char why[200];
    fin_material m = lee_sacks(FIN_MATERIAL_LEE_SACKS, 0.1, 2.0, 0.3, 100.0);
    TEST_CHECK(fin_material_check(&m, why, sizeof why) == 0, "valid: %s", why);
    m.c0 = 0.0;
    TEST_CHECK(fin_material_check(&m, why, sizeof why) != 0 && strstr(why, "c0"), "c0 = 0: %s",
               why);
    m.c0 = 0.1;
    m.c1 = -1.0;
    TEST_CHECK(fin_material_check(&m, why, sizeof why) != 0 && strstr(why, "c1"), "c1 < 0");
    m.c1 = 0.0; /* allowed: neo-Hookean-like */
    TEST_CHECK(fin_material_check(&m, why, sizeof why) == 0, "c1 = 0 allowed");
    m.c2 = NAN;
    TEST_CHECK(fin_material_check(&m, why, sizeof why) != 0 && strstr(why, "c2"), "c2 NaN");
    m.c2 = 0.3;
    m.k = 0.0;
    TEST_CHECK(fin_material_check(&m, why, sizeof why) != 0 && strstr(why, "k "), "k = 0");
    m = lame(FIN_MATERIAL_SVK, 1.0, 0.0);
    TEST_CHECK(fin_material_check(&m, why, sizeof why) == 0, "SVK nu = 0 allowed: %s", why);
    m.mu = -1.0;
    TEST_CHECK(fin_material_check(&m, why, sizeof why) != 0 && strstr(why, "mu"), "mu < 0");
    m = lame(FIN_MATERIAL_NEO_HOOKEAN, 1.0, 0.3);
    m.lambda = INFINITY;
    TEST_CHECK(fin_material_check(&m, why, sizeof why) != 0 && strstr(why, "lambda"),
               "lambda inf");
    m.lambda = 1.0;
    m.density = -1.0;
    TEST_CHECK(fin_material_check(&m, why, sizeof why) != 0 && strstr(why, "density"),
               "density < 0");
    m.density = 1e-9;
    m.model = (enum fin_material_model)17;
    TEST_CHECK(fin_material_check(&m, why, sizeof why) != 0, "unknown model");
}

TEST_MAIN(TEST(test_stress_and_tangent_finite_differences), TEST(test_tangent_major_symmetry),
          TEST(test_stress_free_reference), TEST(test_small_strain_moduli),
          TEST(test_plane_stress), TEST(test_homogeneous_stretch), TEST(test_failures),
          TEST(test_parameter_check))
