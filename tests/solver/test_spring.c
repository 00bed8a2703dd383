/* test_spring.c: the tension-only chordae springs of solver/spring.c.
 *
 * Checks: the law at slack and taut (0 and force_taut, continuous slopes),
 * its derivative against finite differences; the spring force against the
 * energy Phi(L) = L0 * integral f(s) ds, integrated analytically here:
 *     toe     (s0 < s < s1)  Phi/L0 = F (s - s0)^3 / (3 w^2),        w = s1 - s0
 *     linear  (s >= s1)      Phi/L0 = F w / 3 + F (s - s1) + F (s - s1)^2 / w
 * (f_a = -dPhi/dx_a by central differences); K = d f_a / d x_a and
 * d f_a / d x_b = -K against central differences of the force, away from the
 * kinks; exact zeros for a slack spring; parameter checks.
 */
#include "spring.h"
#include "test.h"

#include <string.h>

static unsigned long long rng_state = 0x2545F4914F6CDD1DULL;
static double uniform(void) /* [-1, 1) */
{
    rng_state ^= rng_state << 13;
    rng_state ^= rng_state >> 7;
    rng_state ^= rng_state << 17;
    return (double)(rng_state >> 11) / 9007199254740992.0 * 2.0 - 1.0;
}

static const fin_spring_law law = {2.0, 1.05, 1.2}; /* N, -, - */

static double energy(const fin_spring_law *g, double L0, const double xa[3], const double xb[3])
{
    double d[3] = {xb[0] - xa[0], xb[1] - xa[1], xb[2] - xa[2]};
    double s = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]) / L0;
    double s0 = g->stretch_slack, s1 = g->stretch_taut, F = g->force_taut, w = s1 - s0;
    if (s <= s0)
        return 0.0;
    if (s < s1)
        return L0 * F * pow(s - s0, 3) / (3.0 * w * w);
    return L0 * (F * w / 3.0 + F * (s - s1) + F * (s - s1) * (s - s1) / w);
}

static void test_law_values_and_continuity(void)
{
    double f, df, fl, dfl, fr, dfr;
    const double s0 = law.stretch_slack, s1 = law.stretch_taut, F = law.force_taut;
    fin_spring_law_evaluate(&law, 0.5, &f, &df);
    TEST_CHECK(f == 0.0 && df == 0.0, "slack: exact zeros, got %g %g", f, df);
    fin_spring_law_evaluate(&law, s0, &f, &df);
    TEST_CHECK(f == 0.0 && df == 0.0, "at slack: 0, got %g %g", f, df);
    fin_spring_law_evaluate(&law, s1, &f, &df);
    TEST_CLOSE(f, F, 0.0, 1e-15, "force_taut at stretch_taut");
    TEST_CLOSE(df, 2.0 * F / (s1 - s0), 0.0, 1e-15, "end slope of the toe");
    const double eps = 1e-9;
    fin_spring_law_evaluate(&law, s1 - eps, &fl, &dfl);
    fin_spring_law_evaluate(&law, s1 + eps, &fr, &dfr);
    TEST_CLOSE(fl, fr, 1e-7, 0.0, "force continuous at taut (jump <= slope * 2e-9)");
    TEST_CLOSE(dfl, dfr, 1e-6, 0.0, "slope continuous at taut: C1 (curvature * 1e-9)");
    fin_spring_law_evaluate(&law, s0 + eps, &fr, &dfr);
    TEST_CLOSE(fr, 0.0, 1e-15, 0.0, "force continuous at slack");
    TEST_CLOSE(dfr, 0.0, 1e-6, 0.0, "slope continuous at slack");
    fin_spring_law_evaluate(&law, 1.5, &f, NULL);
    TEST_CLOSE(f, F + 2.0 * F / (s1 - s0) * (1.5 - s1), 0.0, 1e-14, "linear beyond taut");
    /* derivative vs central differences away from the kinks */
    const double stretches[] = {1.07, 1.1, 1.19, 1.25, 2.0};
    for (int i = 0; i < 5; i++) {
        double s = stretches[i], h = 1e-6, fp, fm;
        fin_spring_law_evaluate(&law, s, &f, &df);
        fin_spring_law_evaluate(&law, s + h, &fp, NULL);
        fin_spring_law_evaluate(&law, s - h, &fm, NULL);
        TEST_CLOSE((fp - fm) / (2 * h), df, 0.0, 1e-8,
                   "central difference h = 1e-6 of a quadratic/linear law: round-off only");
    }
}

static void random_spring(double xa[3], double xb[3], double *L0, double stretch)
{
    double d[3], L = 0.0;
    for (int i = 0; i < 3; i++) {
        xa[i] = 10.0 * uniform();
        d[i] = uniform();
        L += d[i] * d[i];
    }
    L = sqrt(L);
    double length = 5.0 + 10.0 * fabs(uniform()); /* mm */
    for (int i = 0; i < 3; i++)
        xb[i] = xa[i] + d[i] / L * length;
    *L0 = length / stretch;
}

static void test_force_and_tangent_finite_differences(void)
{
    const double stretches[] = {1.06, 1.1, 1.15, 1.19, 1.21, 1.3, 1.8};
    for (int i = 0; i < 7; i++)
        for (int sample = 0; sample < 5; sample++) {
            double xa[3], xb[3], L0, f[3], K[9];
            random_spring(xa, xb, &L0, stretches[i]);
            fin_spring_evaluate(&law, L0, xa, xb, f, K);
            double fscale = 0.0, kscale = 0.0;
            for (int j = 0; j < 3; j++)
                fscale = fmax(fscale, fabs(f[j]));
            for (int j = 0; j < 9; j++)
                kscale = fmax(kscale, fabs(K[j]));
            TEST_CHECK(fscale > 0.0, "taut spring pulls");
            const double h = 1e-6 * L0;
            for (int j = 0; j < 3; j++) {
                double xp[3], xm[3], fp[3], fm[3], fbp[3], fbm[3];
                memcpy(xp, xa, sizeof xp);
                memcpy(xm, xa, sizeof xm);
                xp[j] += h;
                xm[j] -= h;
                /* f_a = -dPhi/dx_a */
                double dphi = (energy(&law, L0, xp, xb) - energy(&law, L0, xm, xb)) / (2 * h);
                TEST_CLOSE(f[j], -dphi, 1e-6 * fscale, 0.0,
                           "force vs central differences of the analytic energy");
                fin_spring_evaluate(&law, L0, xp, xb, fp, NULL);
                fin_spring_evaluate(&law, L0, xm, xb, fm, NULL);
                /* moving b instead: d f_a / d x_b = -K */
                memcpy(xp, xb, sizeof xp);
                memcpy(xm, xb, sizeof xm);
                xp[j] += h;
                xm[j] -= h;
                fin_spring_evaluate(&law, L0, xa, xp, fbp, NULL);
                fin_spring_evaluate(&law, L0, xa, xm, fbm, NULL);
                for (int r = 0; r < 3; r++) {
                    TEST_CLOSE((fp[r] - fm[r]) / (2 * h), K[3 * r + j], 1e-6 * kscale, 0.0,
                               "K = d f_a / d x_a vs central differences, h = 1e-6 L0");
                    TEST_CLOSE((fbp[r] - fbm[r]) / (2 * h), -K[3 * r + j], 1e-6 * kscale, 0.0,
                               "d f_a / d x_b = -K vs central differences");
                }
            }
            for (int r = 0; r < 3; r++)
                for (int c = 0; c < r; c++)
                    TEST_CLOSE(K[3 * r + c], K[3 * c + r], 1e-14 * kscale, 0.0,
                               "K is symmetric (Hessian of Phi)");
        }
}

static void test_slack_spring_zero(void)
{
    double xa[3], xb[3], L0, f[3] = {1, 1, 1}, K[9];
    for (int i = 0; i < 9; i++)
        K[i] = 1.0;
    random_spring(xa, xb, &L0, 0.8);
    fin_spring_evaluate(&law, L0, xa, xb, f, K);
    for (int i = 0; i < 3; i++)
        TEST_CHECK(f[i] == 0.0, "slack: f exactly 0");
    for (int i = 0; i < 9; i++)
        TEST_CHECK(K[i] == 0.0, "slack: K exactly 0");
    random_spring(xa, xb, &L0, 1.05); /* at slack: zero too (C1 toe) */
    fin_spring_evaluate(&law, L0 * (1.0 + 1e-12), xa, xb, f, K);
    for (int i = 0; i < 3; i++)
        TEST_CHECK(f[i] == 0.0, "just below slack: 0");
    fin_spring_evaluate(&law, L0, xa, xa, f, K); /* coincident points */
    for (int i = 0; i < 3; i++)
        TEST_CHECK(f[i] == 0.0 && isfinite(K[i]), "zero length: zeros, no NaN");
}

/* fin_spring_law_energy against the closed form above and against composite
 * Simpson integration of the force law (exact on each quadratic/linear piece
 * when a node sits on each kink: 1e-12 relative is round-off). */
static void test_law_energy(void)
{
    const double s0 = law.stretch_slack, s1 = law.stretch_taut;
    const double stretches[] = {0.5, s0, 1.06, 1.1, 1.19, s1, 1.21, 1.3, 1.8};
    double origin[3] = {0.0, 0.0, 0.0};
    for (int i = 0; i < 9; i++) {
        double s = stretches[i], L0 = 7.0;
        double end[3] = {L0 * s, 0.0, 0.0};
        double e = L0 * fin_spring_law_energy(&law, s);
        TEST_CLOSE(e, energy(&law, L0, origin, end), 1e-14, 1e-12, "closed form of Phi (round-off)");
        /* Simpson over [0, s0], [s0, min(s, s1)], [s1, s] (each piece a polynomial of
         * degree <= 2: Simpson is exact) */
        double cuts[4] = {0.0, fmin(s, s0), fmin(s, s1), s}, integral = 0.0;
        for (int k = 0; k < 3; k++) {
            double a = cuts[k], b = cuts[k + 1], fa, fm, fb;
            if (b <= a)
                continue;
            fin_spring_law_evaluate(&law, a, &fa, NULL);
            fin_spring_law_evaluate(&law, 0.5 * (a + b), &fm, NULL);
            fin_spring_law_evaluate(&law, b, &fb, NULL);
            integral += (b - a) / 6.0 * (fa + 4.0 * fm + fb);
        }
        TEST_CLOSE(fin_spring_law_energy(&law, s), integral, 1e-14, 1e-12,
                   "energy = integral of the force (Simpson exact on each piece)");
    }
}

static void test_law_check(void)
{
    char why[160];
    TEST_CHECK(fin_spring_law_check(&law, why, sizeof why) == 0, "valid: %s", why);
    fin_spring_law bad = law;
    bad.force_taut = 0.0;
    TEST_CHECK(fin_spring_law_check(&bad, why, sizeof why) != 0 && strstr(why, "force"),
               "force 0: %s", why);
    bad = law;
    bad.stretch_taut = bad.stretch_slack;
    TEST_CHECK(fin_spring_law_check(&bad, why, sizeof why) != 0 && strstr(why, "stretch"),
               "slack = taut");
    bad = law;
    bad.stretch_slack = 0.0;
    TEST_CHECK(fin_spring_law_check(&bad, why, sizeof why) != 0, "slack 0");
    bad = law;
    bad.stretch_taut = NAN;
    TEST_CHECK(fin_spring_law_check(&bad, why, sizeof why) != 0, "NaN");
}

TEST_MAIN(TEST(test_law_values_and_continuity), TEST(test_force_and_tangent_finite_differences),
          TEST(test_slack_spring_zero), TEST(test_law_energy), TEST(test_law_check))
