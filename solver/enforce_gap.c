/* enforce_gap.c: enforcement traction on one face (formulas in enforce_gap.h).
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#include "enforce_gap.h"

#include "geom.h"

#include <math.h>
#include <string.h>

/* Bilinear shape functions and derivatives at (xi, eta); nodes at
 * (-1,-1), (1,-1), (1,1), (-1,1). */
static void shape_quad(double xi, double eta, double N[4], double dxi[4], double deta[4])
{
    const double sx[4] = {-1, 1, 1, -1}, sy[4] = {-1, -1, 1, 1};
    for (int a = 0; a < 4; a++) {
        N[a] = 0.25 * (1 + sx[a] * xi) * (1 + sy[a] * eta);
        dxi[a] = 0.25 * sx[a] * (1 + sy[a] * eta);
        deta[a] = 0.25 * sy[a] * (1 + sx[a] * xi);
    }
}

/* The nearest admissible hit of the line x + s n on the target (either side). */
static int nearest_hit(const fin_enforce_target *target, const double x[3], const double n[3],
                       int64_t *triangle, double p0[3], double normal[3])
{
    fin_bvh_hit forward, backward;
    int hits = fin_bvh_ray(target->bvh, x, n, target->search_radius, &forward, &backward);
    if (hits == 0)
        return 0;
    const fin_bvh_hit *candidates[2] = {&forward, &backward};
    /* try the nearer one first */
    if (forward.triangle >= 0 && backward.triangle >= 0 && fabs(backward.t) < fabs(forward.t)) {
        candidates[0] = &backward;
        candidates[1] = &forward;
    }
    for (int k = 0; k < 2; k++) {
        const fin_bvh_hit *hit = candidates[k];
        if (hit->triangle < 0)
            continue;
        const int64_t *ids = target->triangles + 3 * hit->triangle;
        const double *a = target->points + 3 * ids[0];
        const double *b = target->points + 3 * ids[1];
        const double *c = target->points + 3 * ids[2];
        double N[3];
        if (fin_geom_triangle_normal(a, b, c, N) <= 0.0)
            continue;
        if (fabs(fin_geom_dot(N, n)) < FIN_ENFORCE_MIN_COSINE)
            continue;
        *triangle = hit->triangle;
        memcpy(p0, a, 3 * sizeof *p0);
        memcpy(normal, N, 3 * sizeof *normal);
        return 1;
    }
    return 0;
}

int fin_enforce_face(const fin_enforce_target *target, const double x[12], double penalty,
                     fin_enforce_point points[4], double f[12], double K[144])
{
    const double g_pt = 1.0 / sqrt(3.0);
    const double gauss_xi[4] = {-g_pt, g_pt, g_pt, -g_pt};
    const double gauss_eta[4] = {-g_pt, -g_pt, g_pt, g_pt};
    int hits = 0;
    memset(f, 0, 12 * sizeof *f);
    if (K)
        memset(K, 0, 144 * sizeof *K);
    for (int q = 0; q < 4; q++) {
        double N[4], dxi[4], deta[4];
        shape_quad(gauss_xi[q], gauss_eta[q], N, dxi, deta);
        double xq[3] = {0, 0, 0}, a1[3] = {0, 0, 0}, a2[3] = {0, 0, 0};
        for (int a = 0; a < 4; a++)
            for (int i = 0; i < 3; i++) {
                xq[i] += N[a] * x[3 * a + i];
                a1[i] += dxi[a] * x[3 * a + i];
                a2[i] += deta[a] * x[3 * a + i];
            }
        double m[3], n[3];
        fin_geom_cross(a1, a2, m);
        double j = fin_geom_norm(m);
        fin_enforce_point *state = &points[q];
        int64_t previous = state->triangle;
        state->gap = 0.0;
        state->triangle = -1;
        state->weight_area = j; /* Gauss weight 1 */
        if (!(j > 0.0))
            continue;
        for (int i = 0; i < 3; i++)
            n[i] = m[i] / j;
        double p0[3], Nt[3];
        int64_t triangle;
        if (target->frozen) {
            /* the last hit's triangle, its plane extended (smooth in x) */
            if (previous < 0)
                continue;
            const int64_t *ids = target->triangles + 3 * previous;
            const double *ta = target->points + 3 * ids[0];
            if (fin_geom_triangle_normal(ta, target->points + 3 * ids[1], target->points + 3 * ids[2], Nt) <= 0.0 ||
                fabs(fin_geom_dot(Nt, n)) < FIN_ENFORCE_MIN_COSINE)
                continue;
            triangle = previous;
            memcpy(p0, ta, sizeof p0);
        } else if (!nearest_hit(target, xq, n, &triangle, p0, Nt))
            continue;
        hits++;
        double cosine = fin_geom_dot(n, Nt);
        double d[3] = {p0[0] - xq[0], p0[1] - xq[1], p0[2] - xq[2]};
        double gap = fin_geom_dot(d, Nt) / cosine;
        state->gap = gap;
        state->triangle = triangle;
        double slope;
        double traction = state->lambda + penalty * fin_enforce_traction_gap(target, state, gap, &slope); /* MPa, along n */
        if (target->repulsive_only && traction >= 0.0)
            continue;
        for (int a = 0; a < 4; a++)
            for (int i = 0; i < 3; i++)
                f[3 * a + i] += N[a] * traction * m[i];
        if (!K)
            continue;
        /* v = n - N/(n.N); dg/dx_b = -N_b Nt/cos + (g/j) [-dxi_b (v x a2) + deta_b (v x a1)] */
        double v[3], v_a1[3], v_a2[3];
        for (int i = 0; i < 3; i++)
            v[i] = n[i] - Nt[i] / cosine;
        fin_geom_cross(v, a1, v_a1);
        fin_geom_cross(v, a2, v_a2);
        for (int b = 0; b < 4; b++) {
            double dg[3];
            for (int k = 0; k < 3; k++)
                dg[k] = -N[b] * Nt[k] / cosine + (gap / j) * (-dxi[b] * v_a2[k] + deta[b] * v_a1[k]);
            /* dm/dx_b = -dxi_b [a2]x + deta_b [a1]x, with [a]x w = a x w */
            double dm[3][3];
            for (int i = 0; i < 3; i++)
                for (int k = 0; k < 3; k++)
                    dm[i][k] = 0.0;
            const double c2 = -dxi[b], c1 = deta[b];
            /* [a]x = [[0,-a3,a2],[a3,0,-a1],[-a2,a1,0]] */
            dm[0][1] = c2 * -a2[2] + c1 * -a1[2];
            dm[0][2] = c2 * a2[1] + c1 * a1[1];
            dm[1][0] = c2 * a2[2] + c1 * a1[2];
            dm[1][2] = c2 * -a2[0] + c1 * -a1[0];
            dm[2][0] = c2 * -a2[1] + c1 * -a1[1];
            dm[2][1] = c2 * a2[0] + c1 * a1[0];
            for (int a = 0; a < 4; a++)
                for (int i = 0; i < 3; i++)
                    for (int k = 0; k < 3; k++)
                        K[(3 * a + i) * 12 + 3 * b + k] +=
                            N[a] * (penalty * slope * m[i] * dg[k] + traction * dm[i][k]);
        }
    }
    return hits;
}
