/* synthetic.c: geometry of the synthetic test cases (see synthetic.h).
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#include "synthetic.h"

#include "curve.h"
#include "log.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

int fin_synth_params_default(int test_case, fin_synth_params *p)
{
    memset(p, 0, sizeof *p);
    p->test_case = test_case;
    switch (test_case) {
    case 1:
        p->curve_points = 32;
        p->radius = 10.0;
        break;
    case 2:
        p->curve_points = 13;
        p->orifice_radius = 12.0;
        p->half_span = 50.0 * M_PI / 180.0;
        p->leaflet_height = 16.0;
        p->tilt = 30.0 * M_PI / 180.0;
        p->papillary_depth = 24.0;
        p->papillary_radius = 0.0; /* on the axis, below the coaptation line (configs/tc2.ini) */
        p->chordae = 9;
        p->chordae_closed_depth = 6.0;
        break;
    case 3:
        p->curve_points = 40;
        p->cc_diameter = 34.0;
        p->sl_diameter = 26.0;
        p->anterior_depth = 6.0;
        p->saddle_ratio = 0.15;
        p->anterior_height = 22.0;
        p->posterior_height = 13.0;
        p->commissure_height = 4.0;
        p->tilt = 15.0 * M_PI / 180.0;
        p->papillary_depth = 22.0;
        p->papillary_radius = 9.5;
        p->papillary_offset = 2.0;
        p->chordae = 24;
        p->chordae_closed_depth = 6.0;
        break;
    default:
        return fin_error(FIN_ERR_USAGE, "unknown test case %d (1, 2 or 3)", test_case);
    }
    return FIN_OK;
}

static int curve_alloc(fin_synth_curve *c, const char *name, int closed, size_t n)
{
    snprintf(c->name, sizeof c->name, "%s", name);
    c->closed = closed;
    c->n = n;
    c->points = fin_calloc(3 * n, sizeof *c->points);
    return c->points ? FIN_OK : fin_error(FIN_ERR_MEMORY, "out of memory for a curve");
}

void fin_synth_destroy(fin_synth_case **synth)
{
    if (!synth || !*synth)
        return;
    fin_synth_case *s = *synth;
    for (int i = 0; i < 2; i++) {
        fin_free(s->annulus[i].points);
        fin_free(s->free_edge[i].points);
    }
    fin_free(s->insertions);
    fin_free(s->chord_tip);
    fin_free(s->rest_length);
    fin_free(s);
    *synth = NULL;
}

static double dist3(const double *a, const double *b)
{
    return sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
}

/* TC3 annulus point at phi. */
static void tc3_annulus(const fin_synth_params *p, double phi, double x[3])
{
    double c = cos(phi);
    double depth = c >= 0 ? p->anterior_depth : p->sl_diameter - p->anterior_depth;
    x[0] = 0.5 * p->cc_diameter * sin(phi);
    x[1] = -depth * c;
    x[2] = 0.5 * p->saddle_ratio * p->cc_diameter * cos(2 * phi);
}

/* Chordae: n insertion points evenly spaced by arc length on each free-edge curve,
 * each to the nearest tip.  Rest length: the distance from the tip to the
 * insertion point lowered or raised to closed_depth below the annular plane
 * (height plane_z): chordae are slack while the valve is open and straighten
 * when the free edge closes to that depth, as in a real valve (taut in the
 * open, diastolic geometry they would keep it from closing). */
static int add_chordae(fin_synth_case *s, size_t per_curve_or_total, int per_curve, double plane_z,
                       double closed_depth)
{
    size_t total = per_curve ? per_curve_or_total * s->n_pairs : per_curve_or_total;
    s->n_chordae = total;
    s->insertions = fin_malloc(3 * total * sizeof *s->insertions);
    s->chord_tip = fin_malloc(total * sizeof *s->chord_tip);
    s->rest_length = fin_malloc(total * sizeof *s->rest_length);
    if (!s->insertions || !s->chord_tip || !s->rest_length)
        return fin_error(FIN_ERR_MEMORY, "out of memory for chordae");
    size_t k = 0;
    for (size_t l = 0; l < s->n_pairs; l++) {
        fin_curve *curve = NULL;
        FIN_CALL(fin_curve_create(s->free_edge[l].points, s->free_edge[l].n, s->free_edge[l].closed,
                                  "synthetic free edge", &curve));
        double L = fin_curve_length(curve);
        size_t n = per_curve ? per_curve_or_total : total;
        for (size_t i = 0; i < n; i++, k++) {
            /* open curves: interior points (i + 1/2)/n; closed: offset half a step from
             * the first commissure so no chord sits exactly on a commissure */
            double sfrac = ((double)i + 0.5) / (double)n;
            fin_curve_point_at(curve, sfrac * L, s->insertions + 3 * k, NULL);
            int best = 0;
            double bd = HUGE_VAL;
            for (size_t t = 0; t < s->n_tips; t++) {
                double d = dist3(s->insertions + 3 * k, s->tips + 3 * t);
                if (d < bd) {
                    bd = d;
                    best = (int)t;
                }
            }
            s->chord_tip[k] = best;
            double closed[3] = {s->insertions[3 * k], s->insertions[3 * k + 1], plane_z - closed_depth};
            s->rest_length[k] = dist3(closed, s->tips + 3 * best);
            if (!(s->rest_length[k] > 0.0))
                return fin_error(FIN_ERR_INPUT, "chord %zu: its tip lies at the closed insertion point "
                                                "(chordae_closed_depth %g mm)", k, closed_depth);
        }
        fin_curve_destroy(&curve);
    }
    return FIN_OK;
}

int fin_synth_build(const fin_synth_params *p, fin_synth_case **out)
{
    int status = FIN_OK;
    *out = NULL;
    fin_synth_case *s = fin_calloc(1, sizeof *s);
    if (!s)
        return fin_error(FIN_ERR_MEMORY, "out of memory for a synthetic case");
    s->test_case = p->test_case;
    s->atrium[2] = 1;
    size_t n = (size_t)(p->curve_points > 3 ? p->curve_points : 3);
    if (p->test_case == 1) {
        if (!(p->radius > 0))
            FIN_TRY(fin_error(FIN_ERR_INPUT, "TC1: radius must be positive"));
        s->n_pairs = 1;
        FIN_TRY(curve_alloc(&s->annulus[0], "boundary", 1, n));
        for (size_t i = 0; i < n; i++) {
            double phi = 2 * M_PI * (double)i / (double)n;
            s->annulus[0].points[3 * i] = p->radius * cos(phi);
            s->annulus[0].points[3 * i + 1] = p->radius * sin(phi);
        }
    } else if (p->test_case == 2) {
        if (!(p->orifice_radius > 0 && p->leaflet_height > 0 && p->half_span > 0 &&
              p->half_span < 0.5 * M_PI))
            FIN_TRY(fin_error(FIN_ERR_INPUT, "TC2: radius, height must be positive and the half span "
                                             "in (0, 90) deg"));
        s->n_pairs = 2;
        s->n_tips = 2;
        for (int l = 0; l < 2; l++) {
            char name[32];
            snprintf(name, sizeof name, "annulus_%d", l + 1);
            FIN_TRY(curve_alloc(&s->annulus[l], name, 0, n));
            snprintf(name, sizeof name, "free_edge_%d", l + 1);
            FIN_TRY(curve_alloc(&s->free_edge[l], name, 0, n));
            /* leaflet 1 centred on -y, leaflet 2 on +y; both arcs run counter-clockwise
             * seen from +z.  e: from the valve axis to the middle of the leaflet's arc,
             * t: along the arc's chord (the coaptation line). */
            double centre = l == 0 ? -0.5 * M_PI : 0.5 * M_PI;
            double e[2] = {cos(centre), sin(centre)}, t[2] = {-sin(centre), cos(centre)};
            double R = p->orifice_radius, H = p->leaflet_height, zc = p->chordae_closed_depth;
            double open_out = R - H * sin(p->tilt); /* the free edge's plane, from the axis */
            double overlap = sqrt(H * H - zc * zc) - R;
            if (!(overlap > 0.0))
                FIN_TRY(fin_error(FIN_ERR_INPUT, "TC2: leaflet_height %g mm is too short to reach the "
                                                 "valve axis at chordae_closed_depth %g mm below an "
                                                 "orifice of radius %g mm",
                                  H, zc, R));
            for (size_t i = 0; i < n; i++) {
                double psi = centre - p->half_span + 2 * p->half_span * (double)i / (double)(n - 1);
                double *a = s->annulus[l].points + 3 * i, *f = s->free_edge[l].points + 3 * i;
                a[0] = R * cos(psi);
                a[1] = R * sin(psi);
                a[2] = 0;
                /* the ruling from a keeps its place `along` the coaptation line; its length
                 * takes the free edge, closed, to `overlap` past the axis at depth zc */
                double along = R * sin(psi - centre), radial = R * cos(psi - centre);
                double length = hypot(radial + overlap, zc);
                double drop2 = length * length - (radial - open_out) * (radial - open_out);
                if (!(drop2 > 0.0))
                    FIN_TRY(fin_error(FIN_ERR_INPUT, "TC2: leaflet_tilt %g deg leaves the free edge "
                                                     "out of reach at the end of the arc",
                                      p->tilt * 180.0 / M_PI));
                f[0] = along * t[0] + open_out * e[0];
                f[1] = along * t[1] + open_out * e[1];
                f[2] = -sqrt(drop2);
            }
            s->tips[3 * l] = 0;
            s->tips[3 * l + 1] = (l == 0 ? -1 : 1) * p->papillary_radius;
            s->tips[3 * l + 2] = -p->papillary_depth;
        }
        FIN_TRY(add_chordae(s, (size_t)(p->chordae > 0 ? p->chordae : 0), 1, 0.0, p->chordae_closed_depth));
        /* closed, the free edges lie on the coaptation line (the chord axis through the
         * valve axis): a chord is straight when its insertion has moved there */
        size_t per = (size_t)(p->chordae > 0 ? p->chordae : 0);
        for (size_t k = 0; k < s->n_chordae; k++) {
            double centre = k / per == 0 ? -0.5 * M_PI : 0.5 * M_PI;
            double e[2] = {cos(centre), sin(centre)};
            const double *q = s->insertions + 3 * k;
            double radial = q[0] * e[0] + q[1] * e[1];
            double closed[3] = {q[0] - radial * e[0], q[1] - radial * e[1], -p->chordae_closed_depth};
            s->rest_length[k] = dist3(closed, s->tips + 3 * (size_t)s->chord_tip[k]);
        }
    } else if (p->test_case == 3) {
        if (!(p->cc_diameter > 0 && p->sl_diameter > p->anterior_depth && p->anterior_depth > 0 &&
              p->commissure_height > 0 && p->anterior_height >= p->commissure_height &&
              p->posterior_height >= p->commissure_height))
            FIN_TRY(fin_error(FIN_ERR_INPUT, "TC3: inconsistent dimensions (need SL > anterior depth > 0, "
                                             "leaflet heights >= commissure height > 0)"));
        if (n % 2)
            n++; /* commissures at control points 1 and n/2 + 1 */
        s->n_pairs = 1;
        FIN_TRY(curve_alloc(&s->annulus[0], "annulus", 1, n));
        FIN_TRY(curve_alloc(&s->free_edge[0], "free_edge", 1, n));
        double centroid[3] = {0, 0, 0};
        for (size_t i = 0; i < n; i++) {
            double phi = -0.5 * M_PI + 2 * M_PI * (double)i / (double)n;
            tc3_annulus(p, phi, s->annulus[0].points + 3 * i);
            for (int k = 0; k < 3; k++)
                centroid[k] += s->annulus[0].points[3 * i + (size_t)k] / (double)n;
        }
        for (size_t i = 0; i < n; i++) {
            /* r: relative position in the leaflet; first half anterior, second posterior */
            size_t half = n / 2;
            double r = (double)(i % half) / (double)half;
            double mid = i < half ? p->anterior_height : p->posterior_height;
            double sr = sin(M_PI * r);
            double H = p->commissure_height + (mid - p->commissure_height) * sr * sr;
            const double *a = s->annulus[0].points + 3 * i;
            double in[2] = {centroid[0] - a[0], centroid[1] - a[1]};
            double ln = sqrt(in[0] * in[0] + in[1] * in[1]);
            double *f = s->free_edge[0].points + 3 * i;
            f[0] = a[0] + H * sin(p->tilt) * in[0] / ln;
            f[1] = a[1] + H * sin(p->tilt) * in[1] / ln;
            f[2] = a[2] - H * cos(p->tilt);
        }
        s->n_commissures = 2;
        snprintf(s->labels[0], sizeof s->labels[0], "PM");
        snprintf(s->labels[1], sizeof s->labels[1], "AL");
        for (int k = 0; k < 3; k++) {
            s->commissures[k] = s->annulus[0].points[k];
            s->commissures[3 + k] = s->annulus[0].points[3 * (n / 2) + (size_t)k];
            s->commissures_free_edge[k] = s->free_edge[0].points[k];
            s->commissures_free_edge[3 + k] = s->free_edge[0].points[3 * (n / 2) + (size_t)k];
        }
        s->n_tips = 2;
        double zmean = centroid[2];
        s->tips[0] = -p->papillary_radius; /* posteromedial, below PM */
        s->tips[1] = p->papillary_offset;
        s->tips[2] = zmean - p->papillary_depth;
        s->tips[3] = p->papillary_radius; /* anterolateral, below AL */
        s->tips[4] = p->papillary_offset;
        s->tips[5] = zmean - p->papillary_depth;
        FIN_TRY(add_chordae(s, (size_t)(p->chordae > 0 ? p->chordae : 0), 0, zmean, p->chordae_closed_depth));
    } else {
        FIN_TRY(fin_error(FIN_ERR_USAGE, "unknown test case %d (1, 2 or 3)", p->test_case));
    }
    *out = s;
    s = NULL;
cleanup:
    fin_synth_destroy(&s);
    return status;
}
