/* annulus_map.c: annular displacement by relative arc length between
 * commissures (see annulus_map.h).
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#include "annulus_map.h"

#include "log.h"

#include <math.h>

/* Segment start and length (on @p curve with commissures sc[0..k-1]) holding arc length s. */
static void locate(const fin_curve *curve, const double *sc, size_t k, double s, size_t *seg,
                   double *fraction)
{
    double L = fin_curve_length(curve);
    if (k == 0) {
        *seg = 0;
        *fraction = s / L;
        return;
    }
    if (k == 1) {
        *seg = 0;
        *fraction = fin_curve_forward_distance(curve, sc[0], s) / L;
        return;
    }
    for (size_t j = 0; j < k; j++) {
        double len = fin_curve_forward_distance(curve, sc[j], sc[(j + 1) % k]);
        double d = fin_curve_forward_distance(curve, sc[j], s);
        if (d < len || j == k - 1) {
            *seg = j;
            *fraction = len > 0 ? d / len : 0;
            return;
        }
    }
}

void fin_annulus_map_point(const fin_annulus_pair *pair, const double x[3], double u[3],
                           double *off_curve)
{
    double s = 0, d = 0;
    fin_curve_project(pair->diastolic, x, &s, &d, NULL);
    size_t seg = 0, k = pair->n_commissures;
    double f = 0;
    locate(pair->diastolic, pair->s_diastolic, k, s, &seg, &f);
    double S;
    const fin_curve *sys = pair->systolic;
    if (k == 0)
        S = f * fin_curve_length(sys);
    else if (k == 1)
        S = pair->s_systolic[0] + f * fin_curve_length(sys);
    else {
        double len = fin_curve_forward_distance(sys, pair->s_systolic[seg],
                                                pair->s_systolic[(seg + 1) % k]);
        S = pair->s_systolic[seg] + f * len;
    }
    double y[3];
    fin_curve_point_at(sys, S, y, NULL);
    for (int i = 0; i < 3; i++)
        u[i] = y[i] - x[i];
    if (off_curve)
        *off_curve = d;
}

int fin_annulus_pair_check(const fin_annulus_pair *pair, const char *where)
{
    size_t k = pair->n_commissures;
    for (int c = 0; c < 2; c++) {
        const fin_curve *curve = c ? pair->systolic : pair->diastolic;
        const double *sc = c ? pair->s_systolic : pair->s_diastolic;
        if (!fin_curve_closed(curve))
            return fin_error(FIN_ERR_INPUT, "%s: the %s annulus curve must be closed", where,
                             c ? "systolic" : "diastolic");
        double prev = 0;
        for (size_t j = 1; j < k; j++) {
            double d = fin_curve_forward_distance(curve, sc[0], sc[j]);
            if (!(d > prev))
                return fin_error(FIN_ERR_INPUT,
                                 "%s: commissure %zu is out of order along the %s annulus (give the "
                                 "commissures in the same order on both curves, and both curves in "
                                 "the same direction)",
                                 where, j + 1, c ? "systolic" : "diastolic");
            prev = d;
        }
    }
    return FIN_OK;
}

double fin_curve_height(const fin_curve *curve)
{
    double n[3], c[3];
    fin_curve_vector_area(curve, n);
    fin_curve_centroid(curve, c);
    double nn = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    if (!(nn > 0))
        return 0;
    double L = fin_curve_length(curve), lo = HUGE_VAL, hi = -HUGE_VAL;
    for (int i = 0; i < 720; i++) {
        double p[3];
        fin_curve_point_at(curve, L * i / 720.0, p, NULL);
        double h = ((p[0] - c[0]) * n[0] + (p[1] - c[1]) * n[1] + (p[2] - c[2]) * n[2]) / nn;
        if (h < lo)
            lo = h;
        if (h > hi)
            hi = h;
    }
    return hi - lo;
}
