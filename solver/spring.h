/* spring.h: tension-only nonlinear springs (chordae tendineae).
 *
 * Force-stretch law (the paper's chordae, Ross et al. 2020): zero force below
 * stretch_slack, a quadratic toe f = a (s - s_slack)^2 up to stretch_taut
 * where f = force_taut (so the law is C1 at both ends), then linear with the
 * toe's end slope 2 force_taut / (s_taut - s_slack).  The parameters come
 * from the case config ([chordae] force, stretch_slack, stretch_taut).
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#ifndef FIN_SPRING_H
#define FIN_SPRING_H

typedef struct fin_spring_law {
    double force_taut;    /* N, force reached at stretch_taut */
    double stretch_slack; /* -, no force below */
    double stretch_taut;  /* -, end of the toe region */
} fin_spring_law;

/** Check the law (0 < slack < taut, force > 0); message into @p why. */
int fin_spring_law_check(const fin_spring_law *law, char *why, unsigned long why_size);
/** Force (N) and dForce/dStretch at @p stretch. */
void fin_spring_law_evaluate(const fin_spring_law *law, double stretch, double *force,
                             double *dforce_dstretch);

/**
 * Integral of the force over the stretch, int_0^stretch f ds (N): the spring's
 * energy is rest_length times it (N mm).  Toe F t^3 w / 3 (t = (s - s_slack)/w,
 * w = s_taut - s_slack), then F w / 3 + F (s - s_taut) + k (s - s_taut)^2 / 2.
 */
double fin_spring_law_energy(const fin_spring_law *law, double stretch);

/**
 * One spring of rest length L0 between points a and b: the force on a
 * (f_b = -f_a) and K = d f_a / d x_a (3x3 row-major; d f_a / d x_b = -K).
 * Energy-consistent: f_a = -dPhi/dx_a.  A slack spring gives zeros.
 */
void fin_spring_evaluate(const fin_spring_law *law, double rest_length, const double xa[3],
                         const double xb[3], double force_a[3], double K[9]);

#endif /* FIN_SPRING_H */
