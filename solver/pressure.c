/* pressure.c: follower pressure on a bilinear quad face.
 *
 * Virtual work of a pressure p following the face:
 *     dW = p int (x,xi x x,eta) . dx dxi deta,
 * so f_a = p int N_a n dxi deta with n = x,xi x x,eta (the area-scaled normal),
 * and since dn = dx,xi x x,eta + x,xi x dx,eta = (-[x,eta]x N_b,xi + [x,xi]x N_b,eta) dx_b,
 *     df_a/dx_b = p int N_a ([x,xi]x N_b,eta - [x,eta]x N_b,xi) dxi deta,
 * with [v]x the cross-product matrix.  The integrand is polynomial of degree
 * 3 per direction at most, so 2 x 2 Gauss points integrate it exactly.
 * The summed stiffness of a closed or edge-fixed surface is symmetric (the
 * load is conservative there); per face it is not.
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#include "pressure.h"

#include <string.h>

void fin_pressure_quad(const double x[12], double p, double f[12], double K[144])
{
    static const double nxi[4] = {-1, 1, 1, -1}, neta[4] = {-1, -1, 1, 1};
    const double g = 0.57735026918962576;
    const double gx[4] = {-g, g, g, -g}, ge[4] = {-g, -g, g, g};
    memset(f, 0, 12 * sizeof *f);
    if (K)
        memset(K, 0, 144 * sizeof *K);
    for (int k = 0; k < 4; k++) {
        double N[4], Nx[4], Ne[4], a1[3] = {0, 0, 0}, a2[3] = {0, 0, 0}, n[3];
        for (int a = 0; a < 4; a++) {
            N[a] = 0.25 * (1 + nxi[a] * gx[k]) * (1 + neta[a] * ge[k]);
            Nx[a] = 0.25 * nxi[a] * (1 + neta[a] * ge[k]);
            Ne[a] = 0.25 * neta[a] * (1 + nxi[a] * gx[k]);
            for (int m = 0; m < 3; m++) {
                a1[m] += Nx[a] * x[3 * a + m];
                a2[m] += Ne[a] * x[3 * a + m];
            }
        }
        n[0] = a1[1] * a2[2] - a1[2] * a2[1];
        n[1] = a1[2] * a2[0] - a1[0] * a2[2];
        n[2] = a1[0] * a2[1] - a1[1] * a2[0];
        for (int a = 0; a < 4; a++)
            for (int m = 0; m < 3; m++)
                f[3 * a + m] += p * N[a] * n[m];
        if (!K)
            continue;
        for (int a = 0; a < 4; a++)
            for (int b = 0; b < 4; b++) {
                /* M = [a1]x Ne_b - [a2]x Nx_b, where [v]x w = v x w */
                double v[3], s = p * N[a];
                for (int m = 0; m < 3; m++)
                    v[m] = a1[m] * Ne[b] - a2[m] * Nx[b];
                double *Kab = K + 12 * (3 * a) + 3 * b;
                Kab[0 * 12 + 1] += -s * v[2];
                Kab[0 * 12 + 2] += s * v[1];
                Kab[1 * 12 + 0] += s * v[2];
                Kab[1 * 12 + 2] += -s * v[0];
                Kab[2 * 12 + 0] += -s * v[1];
                Kab[2 * 12 + 1] += s * v[0];
            }
    }
}
