/* spring.c: tension-only nonlinear springs (chordae tendineae).
 *
 * Law (stretch s, slack s0, taut s1, force F at s1; Ross et al. 2020):
 *   f(s) = 0                                  s <= s0
 *        = F ((s - s0) / (s1 - s0))^2         s0 < s < s1   (quadratic toe)
 *        = F + 2 F / (s1 - s0) (s - s1)       s >= s1       (linear)
 * which is C1 at s0 (f = f' = 0) and at s1 (f = F, f' = 2 F / (s1 - s0)).
 *
 * Spring between a and b, rest length L0: d = xb - xa, L = |d|, n = d / L,
 * s = L / L0.  Energy Phi = L0 * integral_0^s f, so dPhi/dxa = -f n and the
 * force on a is f_a = -dPhi/dxa = f n (pulls a toward b).  Its derivative:
 *   K = d f_a / d xa = -(f' / L0) n n^T - (f / L) (I - n n^T),
 * symmetric; d f_a / d xb = -K.  A slack spring (s <= s0) gives exact zeros.
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#include "spring.h"

#include <math.h>
#include <stdio.h>

int fin_spring_law_check(const fin_spring_law *law, char *why, unsigned long why_size)
{
    char dummy[8];
    if (!why || why_size == 0) {
        why = dummy;
        why_size = sizeof dummy;
    }
    why[0] = '\0';
    if (!law) {
        snprintf(why, why_size, "no spring law");
        return 1;
    }
    if (!(isfinite(law->force_taut) && law->force_taut > 0.0)) {
        snprintf(why, why_size, "force must be finite and > 0 (got %g N)", law->force_taut);
        return 1;
    }
    if (!(isfinite(law->stretch_slack) && isfinite(law->stretch_taut) &&
          law->stretch_slack > 0.0 && law->stretch_slack < law->stretch_taut)) {
        snprintf(why, why_size, "need 0 < stretch_slack < stretch_taut (got %g and %g)",
                 law->stretch_slack, law->stretch_taut);
        return 1;
    }
    return 0;
}

void fin_spring_law_evaluate(const fin_spring_law *law, double stretch, double *force,
                             double *dforce_dstretch)
{
    double f = 0.0, df = 0.0;
    double s0 = law->stretch_slack, s1 = law->stretch_taut, F = law->force_taut;
    double width = s1 - s0;
    if (stretch > s0) {
        if (stretch < s1) {
            double t = (stretch - s0) / width;
            f = F * t * t;
            df = 2.0 * F * t / width;
        } else {
            df = 2.0 * F / width;
            f = F + df * (stretch - s1);
        }
    }
    if (force)
        *force = f;
    if (dforce_dstretch)
        *dforce_dstretch = df;
}

double fin_spring_law_energy(const fin_spring_law *law, double stretch)
{
    double s0 = law->stretch_slack, s1 = law->stretch_taut, F = law->force_taut;
    double width = s1 - s0;
    if (stretch <= s0)
        return 0.0;
    if (stretch < s1) {
        double t = (stretch - s0) / width;
        return F * t * t * t * width / 3.0;
    }
    double k = 2.0 * F / width, e = stretch - s1;
    return F * width / 3.0 + F * e + 0.5 * k * e * e;
}

void fin_spring_evaluate(const fin_spring_law *law, double rest_length, const double xa[3],
                         const double xb[3], double force_a[3], double K[9])
{
    double d[3] = {xb[0] - xa[0], xb[1] - xa[1], xb[2] - xa[2]};
    double L = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    double f = 0.0, df = 0.0;
    if (rest_length > 0.0 && L > 0.0)
        fin_spring_law_evaluate(law, L / rest_length, &f, &df);
    if (f == 0.0 && df == 0.0) {
        for (int i = 0; i < 3; i++)
            if (force_a)
                force_a[i] = 0.0;
        if (K)
            for (int i = 0; i < 9; i++)
                K[i] = 0.0;
        return;
    }
    double n[3] = {d[0] / L, d[1] / L, d[2] / L};
    if (force_a)
        for (int i = 0; i < 3; i++)
            force_a[i] = f * n[i];
    if (K) {
        double axial = df / rest_length, geometric = f / L;
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++)
                K[3 * i + j] = -(axial - geometric) * n[i] * n[j] - (i == j ? geometric : 0.0);
    }
}
