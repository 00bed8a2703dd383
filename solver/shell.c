/* shell.c: 4-node finite-strain "7-parameter" director shell.
 *
 * Kinematics (Buechter, Ramm & Roehl 1994, IJNME 37:2551; Betsch, Gruttmann
 * & Stein 1996, CMAME 130:57):
 *     X(xi,eta,zeta) = X_n(xi,eta) + (zeta - zeta0) t D(xi,eta)
 *     x(xi,eta,zeta) = x_n(xi,eta) + (zeta - zeta0) t d(xi,eta),  t = h/2,
 * bilinear interpolation of the nodal surface points and directors,
 * d_a = D_a + w_a with an extensible (not unit) director: no rotation
 * parameters, so large rotations need no special treatment.
 * Covariant base vectors g_1 = x,xi, g_2 = x,eta, g_3 = x,zeta = t d (G_i
 * alike) and the full 3D covariant Green-Lagrange strain
 *     E_ij = (g_i . g_j - G_i . G_j) / 2
 * (all powers of zeta kept).  Locking cures, all on covariant components:
 *   - transverse shear E_13, E_23: ANS/MITC4 (Dvorkin & Bathe 1984), tied at
 *     the edge midpoints (0, -+1) and (-+1, 0) at the same zeta;
 *   - thickness strain E_33: ANS tied at the four nodes and interpolated
 *     bilinearly (Betsch & Stein 1995; Bischoff & Ramm 1997) against
 *     curvature thickness locking;
 *   - EAS: one enhanced thickness strain E~_33 = zeta t^2 alpha, linear
 *     through the thickness (the "7th parameter"), against Poisson thickness
 *     locking in bending.  It is orthogonal to constant stress (integral of
 *     zeta vanishes) so the patch test is kept.
 * The Cartesian strain E = E_ij G^i (x) G^j (contravariant reference basis at
 * the integration point) gives C = I + 2E for the 3D law, used as is (no
 * plane-stress condensation).  With the covariant strain vector
 * e = (E11, E22, E33, 2E12, 2E23, 2E13) and E_voigt = T e, the conjugate
 * stress is T^T S and the tangent T^T D T.  Energy
 *     Pi(q, alpha) = sum_gp W(C) det J w_gp,
 * 2 x 2 Gauss points in plane and 2 or 3 through the thickness.  alpha is
 * condensed: for every q the local equation dPi/dalpha = 0 is solved by
 * Newton (warm start from the stored value), so the element returns the
 * exact gradient and Hessian of the condensed energy
 *     f = dPi/dq,  K = K_qq - k_qa k_aq / k_aa
 * (envelope theorem), which the finite-difference tests check.  Every strain
 * component is a sum of terms w (g_i.g_j - G_i.G_j)/2 with g_i linear in the
 * nodal vectors, so its gradient is w (c_is g_j + c_js g_i)/2 and its Hessian
 * w (c_is c_jt + c_js c_it)/2 I_3 (c: interpolation coefficients of slot s).
 * Cost: the material part sum_gp B^T (T^T D T) B is one stacked product
 * (B of all Gauss points side by side, 24 x 6 n_gp, times its D-weighted
 * copy), its upper triangle only and mirrored (the law's tangent D is
 * symmetric: hyperelastic); the EAS local Newton ends by Taylor's formula
 * (below), saving the material evaluation that would only confirm it
 * (pipeline/bench.d/shell measures a call).
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#include "shell.h"

#include "log.h"

#include <math.h>
#include <string.h>

#define N_SLOT 8 /* x_1..x_4, d_1..d_4 */
#define N_DOF 24
/** EAS updates below this (relative) finish the local Newton by Taylor's formula. */
#define EAS_TAYLOR_STEP 1e-8

/* A point of the element with its interpolation coefficients and bases. */
typedef struct shell_point {
    double c[3][N_SLOT]; /* g_i = sum_s c[i][s] v_s */
    double g[3][3];      /* current covariant base vectors */
    double G[3][3];      /* reference covariant base vectors */
} shell_point;

/* One term of a strain component: w (g_i . g_j - G_i . G_j) / 2 at point p. */
typedef struct shell_term {
    double w;
    const shell_point *p;
    int i, j;
} shell_term;

static const double node_xi[4] = {-1.0, 1.0, 1.0, -1.0};
static const double node_eta[4] = {-1.0, -1.0, 1.0, 1.0};

static double dot3(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static void cross3(const double a[3], const double b[3], double c[3])
{
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}

static void point_evaluate(double xi, double eta, double zeta, double t, double zeta0,
                           const double V[N_SLOT][3], const double v[N_SLOT][3], shell_point *p)
{
    double zz = (zeta - zeta0) * t;
    for (int a = 0; a < 4; a++) {
        double N = 0.25 * (1.0 + node_xi[a] * xi) * (1.0 + node_eta[a] * eta);
        double Nx = 0.25 * node_xi[a] * (1.0 + node_eta[a] * eta);
        double Ne = 0.25 * node_eta[a] * (1.0 + node_xi[a] * xi);
        p->c[0][a] = Nx;
        p->c[0][4 + a] = zz * Nx;
        p->c[1][a] = Ne;
        p->c[1][4 + a] = zz * Ne;
        p->c[2][a] = 0.0;
        p->c[2][4 + a] = t * N;
    }
    /* g_1 = sum_a Nx_a (x_a + zz d_a), g_2 alike with Ne, g_3 = t sum_a N_a d_a */
    for (int m = 0; m < 3; m++) {
        double g0 = 0.0, g1 = 0.0, g2 = 0.0, G0 = 0.0, G1 = 0.0, G2 = 0.0;
        for (int a = 0; a < 4; a++) {
            g0 += p->c[0][a] * v[a][m] + p->c[0][4 + a] * v[4 + a][m];
            g1 += p->c[1][a] * v[a][m] + p->c[1][4 + a] * v[4 + a][m];
            g2 += p->c[2][4 + a] * v[4 + a][m];
            G0 += p->c[0][a] * V[a][m] + p->c[0][4 + a] * V[4 + a][m];
            G1 += p->c[1][a] * V[a][m] + p->c[1][4 + a] * V[4 + a][m];
            G2 += p->c[2][4 + a] * V[4 + a][m];
        }
        p->g[0][m] = g0, p->g[1][m] = g1, p->g[2][m] = g2;
        p->G[0][m] = G0, p->G[1][m] = G1, p->G[2][m] = G2;
    }
}

/* Per integration point data that do not depend on alpha. */
typedef struct shell_gauss {
    double e[6];        /* covariant strain vector (shears doubled) */
    double B[6][N_DOF]; /* de/dq */
    double T[6][6];     /* E_voigt = T e */
    double dV;          /* det J times weights (mm^3) */
    double m;           /* EAS mode: e[2] += m alpha */
    shell_term terms[6][4];
    int n_terms[6];
} shell_gauss;

static const int voigt_i[6] = {0, 1, 2, 0, 1, 0};
static const int voigt_j[6] = {0, 1, 2, 1, 2, 2};

static void gauss_strain(shell_gauss *gp)
{
    memset(gp->e, 0, sizeof gp->e);
    memset(gp->B, 0, sizeof gp->B);
    for (int k = 0; k < 6; k++)
        for (int n = 0; n < gp->n_terms[k]; n++) {
            const shell_term *term = &gp->terms[k][n];
            const shell_point *p = term->p;
            int i = term->i, j = term->j;
            gp->e[k] += term->w * 0.5 * (dot3(p->g[i], p->g[j]) - dot3(p->G[i], p->G[j]));
            for (int s = 0; s < N_SLOT; s++) {
                double ci = p->c[i][s], cj = p->c[j][s];
                if (ci == 0.0 && cj == 0.0)
                    continue;
                for (int mm = 0; mm < 3; mm++)
                    gp->B[k][3 * s + mm] += term->w * 0.5 * (ci * p->g[j][mm] + cj * p->g[i][mm]);
            }
        }
}

/* T from the contravariant basis Gc[i] (T[p][q], p Cartesian, q covariant). */
static void transformation(const double Gc[3][3], double T[6][6])
{
    for (int p = 0; p < 6; p++) {
        int k = voigt_i[p], l = voigt_j[p];
        double fp = p < 3 ? 1.0 : 2.0;
        for (int q = 0; q < 6; q++) {
            int i = voigt_i[q], j = voigt_j[q];
            double value = Gc[i][k] * Gc[j][l];
            if (i != j)
                value = 0.5 * (value + Gc[j][k] * Gc[i][l]);
            T[p][q] = fp * value;
        }
    }
}

/* C (Voigt, not doubled) from e + alpha mode. */
static void right_cauchy_green(const shell_gauss *gp, double alpha, double C[6])
{
    double e[6], E[6];
    memcpy(e, gp->e, sizeof e);
    e[2] += gp->m * alpha;
    for (int p = 0; p < 6; p++) {
        E[p] = 0.0;
        for (int q = 0; q < 6; q++)
            E[p] += gp->T[p][q] * e[q];
    }
    C[0] = 1.0 + 2.0 * E[0];
    C[1] = 1.0 + 2.0 * E[1];
    C[2] = 1.0 + 2.0 * E[2];
    C[3] = E[3]; /* engineering 2 E12 = C12 */
    C[4] = E[4];
    C[5] = E[5];
}

static double det_voigt(const double C[6])
{
    return C[0] * (C[1] * C[2] - C[4] * C[4]) - C[3] * (C[3] * C[2] - C[4] * C[5]) +
           C[5] * (C[3] * C[4] - C[1] * C[5]);
}

int fin_shell_quad_evaluate(const fin_shell_section *section, const double X[12],
                            const double D[12], const double q[24], double *alpha,
                            double *energy, double f[24], double K[576], fin_shell_info *info)
{
    double V[N_SLOT][3], v[N_SLOT][3];
    shell_point nodes[4], ties[3][4], points[3][4];
    shell_gauss gauss[12];
    double t = 0.5 * section->thickness, z0 = section->node_offset;
    int nz = section->thickness_points == 3 ? 3 : 2;
    const double gz2[2] = {-0.57735026918962576, 0.57735026918962576}, wz2[2] = {1.0, 1.0};
    const double gz3[3] = {-0.77459666924148338, 0.0, 0.77459666924148338};
    const double wz3[3] = {5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0};
    const double *gz = nz == 3 ? gz3 : gz2, *wz = nz == 3 ? wz3 : wz2;
    const double g1 = 0.57735026918962576;
    const double gxi[4] = {-g1, g1, g1, -g1}, geta[4] = {-g1, -g1, g1, g1};
    /* Tying points: A (0,-1), C (0,1) for E13; B (-1,0), D (1,0) for E23. */
    const double txi[4] = {0.0, 0.0, -1.0, 1.0}, teta[4] = {-1.0, 1.0, 0.0, 0.0};
    int n_gauss = 4 * nz;

    for (int a = 0; a < 4; a++)
        for (int m = 0; m < 3; m++) {
            V[a][m] = X[3 * a + m];
            V[4 + a][m] = D[3 * a + m];
            v[a][m] = X[3 * a + m] + q[3 * a + m];
            v[4 + a][m] = D[3 * a + m] + q[12 + 3 * a + m];
        }
    for (int a = 0; a < 4; a++)
        point_evaluate(node_xi[a], node_eta[a], 0.0, t, z0, V, v, &nodes[a]);

    double min_ratio = INFINITY;
    for (int kz = 0; kz < nz; kz++) {
        double zeta = gz[kz];
        for (int n = 0; n < 4; n++) {
            point_evaluate(txi[n], teta[n], zeta, t, z0, V, v, &ties[kz][n]);
            point_evaluate(gxi[n], geta[n], zeta, t, z0, V, v, &points[kz][n]);
        }
        for (int n = 0; n < 4; n++) {
            shell_gauss *gp = &gauss[4 * kz + n];
            const shell_point *p = &points[kz][n];
            double xi = gxi[n], eta = geta[n];
            gp->n_terms[0] = gp->n_terms[1] = gp->n_terms[3] = 1;
            gp->terms[0][0] = (shell_term){1.0, p, 0, 0};
            gp->terms[1][0] = (shell_term){1.0, p, 1, 1};
            gp->terms[3][0] = (shell_term){2.0, p, 0, 1};
            gp->n_terms[2] = 4;
            for (int a = 0; a < 4; a++)
                gp->terms[2][a] = (shell_term){0.25 * (1.0 + node_xi[a] * xi) *
                                                   (1.0 + node_eta[a] * eta),
                                               &nodes[a], 2, 2};
            gp->n_terms[4] = 2; /* 2 E23 from B, D */
            gp->terms[4][0] = (shell_term){(1.0 - xi), &ties[kz][2], 1, 2};
            gp->terms[4][1] = (shell_term){(1.0 + xi), &ties[kz][3], 1, 2};
            gp->n_terms[5] = 2; /* 2 E13 from A, C */
            gp->terms[5][0] = (shell_term){(1.0 - eta), &ties[kz][0], 0, 2};
            gp->terms[5][1] = (shell_term){(1.0 + eta), &ties[kz][1], 0, 2};
            gauss_strain(gp);
            double cr[3], det, Gc[3][3];
            cross3(p->G[1], p->G[2], cr);
            det = dot3(p->G[0], cr);
            if (!(det > 0.0))
                return FIN_ERR_NUMERIC;
            cross3(p->G[1], p->G[2], Gc[0]);
            cross3(p->G[2], p->G[0], Gc[1]);
            cross3(p->G[0], p->G[1], Gc[2]);
            for (int i = 0; i < 3; i++)
                for (int m = 0; m < 3; m++)
                    Gc[i][m] /= det;
            transformation(Gc, gp->T);
            gp->dV = det * wz[kz];
            gp->m = zeta * t * t;
        }
    }

    /* Local Newton for the EAS parameter; the material values of the last
     * evaluation are kept for the final pass.  Converged: |d alpha| below
     * 1e-15 (1 + |alpha|), the update itself is then dropped; or |d alpha|
     * below EAS_TAYLOR_STEP (1 + |alpha|): the update is taken and W, S at
     * the new alpha follow from the last evaluation by Taylor's formula
     * (W + S.dE + dE.D.dE/2, S + D dE with dE = T[:,2] m d alpha), exact to
     * O(d alpha^3) resp. O(d alpha^2) = round-off, and the tangent D is kept
     * (relative error O(d alpha)).  Quadratic convergence makes the next
     * update ~1e-16 then, so the evaluation that would only confirm it is
     * skipped (one material pass of ~3.5 per call on the disc benchmark). */
    double a_eas = alpha ? *alpha : 0.0;
    double Wg[12], Sg[12][6], Dg[12][36], detCg[12];
    int iterations = 0, converged = 0;
    for (; iterations < 30; iterations++) {
        double r = 0.0, kaa_local = 0.0;
        for (int n = 0; n < n_gauss; n++) {
            shell_gauss *gp = &gauss[n];
            double C[6], s2 = 0.0, d22 = 0.0;
            right_cauchy_green(gp, a_eas, C);
            detCg[n] = det_voigt(C);
            if (!(detCg[n] > 0.0))
                return FIN_ERR_NUMERIC;
            if (section->material(section->material_context, C, &Wg[n], Sg[n], Dg[n]) != FIN_OK)
                return FIN_ERR_NUMERIC;
            for (int p = 0; p < 6; p++) {
                s2 += gp->T[p][2] * Sg[n][p];
                double row = 0.0;
                for (int qq = 0; qq < 6; qq++)
                    row += Dg[n][6 * p + qq] * gp->T[qq][2];
                d22 += gp->T[p][2] * row;
            }
            r += gp->m * s2 * gp->dV;
            kaa_local += gp->m * gp->m * d22 * gp->dV;
        }
        if (!(kaa_local > 0.0) || !isfinite(r))
            return FIN_ERR_NUMERIC;
        double da = -r / kaa_local;
        if (fabs(da) <= 1e-15 * (1.0 + fabs(a_eas))) {
            converged = 1;
            break;
        }
        a_eas += da;
        if (fabs(da) <= EAS_TAYLOR_STEP * (1.0 + fabs(a_eas))) {
            for (int n = 0; n < n_gauss; n++) {
                const shell_gauss *gp = &gauss[n];
                double dE[6], C[6];
                for (int p = 0; p < 6; p++)
                    dE[p] = gp->T[p][2] * gp->m * da;
                for (int p = 0; p < 6; p++) {
                    double DdE = 0.0;
                    for (int qq = 0; qq < 6; qq++)
                        DdE += Dg[n][6 * p + qq] * dE[qq];
                    Wg[n] += (Sg[n][p] + 0.5 * DdE) * dE[p];
                    Sg[n][p] += DdE;
                }
                right_cauchy_green(gp, a_eas, C);
                detCg[n] = det_voigt(C);
                if (!(detCg[n] > 0.0))
                    return FIN_ERR_NUMERIC;
            }
            converged = 1;
            break;
        }
    }
    if (!converged)
        return FIN_ERR_NUMERIC;

    /* Final pass with the converged alpha. */
    double Pi = 0.0, kqa[N_DOF], kaa = 0.0, Hg[N_SLOT][N_SLOT];
    double Bt[N_DOF][6 * 12], DBt[N_DOF][6 * 12];
    memset(kqa, 0, sizeof kqa);
    memset(Hg, 0, sizeof Hg);
    if (f)
        memset(f, 0, N_DOF * sizeof *f);
    for (int n = 0; n < n_gauss; n++) {
        shell_gauss *gp = &gauss[n];
        const double *S = Sg[n], *Dm = Dg[n];
        double W = Wg[n], sigma[6], Dh[6][6], TD[6][6];
        double ratio = sqrt(detCg[n]);
        if (ratio < min_ratio)
            min_ratio = ratio;
        Pi += W * gp->dV;
        for (int qq = 0; qq < 6; qq++) {
            sigma[qq] = 0.0;
            for (int p = 0; p < 6; p++)
                sigma[qq] += gp->T[p][qq] * S[p];
        }
        if (f)
            for (int k = 0; k < 6; k++) {
                double sk = sigma[k] * gp->dV;
                for (int i = 0; i < N_DOF; i++)
                    f[i] += gp->B[k][i] * sk;
            }
        if (!K)
            continue;
        /* Dh = T^T D T */
        for (int p = 0; p < 6; p++)
            for (int qq = 0; qq < 6; qq++) {
                double s = 0.0;
                for (int r = 0; r < 6; r++)
                    s += Dm[6 * p + r] * gp->T[r][qq];
                TD[p][qq] = s;
            }
        for (int p = 0; p < 6; p++)
            for (int qq = 0; qq < 6; qq++) {
                double s = 0.0;
                for (int r = 0; r < 6; r++)
                    s += gp->T[r][p] * TD[r][qq];
                Dh[p][qq] = s * gp->dV;
            }
        /* DB = Dh B (6 x 24), stored transposed next to B: column 6 n + r
         * of the stacked (24 x 6 n_gauss) matrices Bt, DBt */
        double DB[6][N_DOF];
        for (int p = 0; p < 6; p++) {
            for (int i = 0; i < N_DOF; i++)
                DB[p][i] = 0.0;
            for (int r = 0; r < 6; r++) {
                double d = Dh[p][r];
                for (int i = 0; i < N_DOF; i++)
                    DB[p][i] += d * gp->B[r][i];
            }
        }
        for (int i = 0; i < N_DOF; i++) {
            for (int r = 0; r < 6; r++) {
                Bt[i][6 * n + r] = gp->B[r][i];
                DBt[i][6 * n + r] = DB[r][i];
            }
            kqa[i] += DB[2][i] * gp->m;
        }
        kaa += gp->m * gp->m * Dh[2][2];
        /* geometric part */
        for (int k = 0; k < 6; k++) {
            double sk = sigma[k] * gp->dV;
            for (int nt = 0; nt < gp->n_terms[k]; nt++) {
                const shell_term *term = &gp->terms[k][nt];
                const shell_point *p = term->p;
                double wk = 0.5 * term->w * sk;
                for (int s = 0; s < N_SLOT; s++) {
                    double cis = p->c[term->i][s], cjs = p->c[term->j][s];
                    if (cis == 0.0 && cjs == 0.0)
                        continue;
                    for (int u = 0; u < N_SLOT; u++)
                        Hg[s][u] += wk * (cis * p->c[term->j][u] + cjs * p->c[term->i][u]);
                }
            }
        }
    }
    if (K) {
        if (!(kaa > 0.0))
            return FIN_ERR_NUMERIC;
        /* material part sum_gp B^T Dh B = Bt DBt^T: upper triangle, mirrored */
        for (int i = 0; i < N_DOF; i++)
            for (int j = i; j < N_DOF; j++) {
                /* six partial sums (one per strain component): independent
                 * chains the compiler pairs into vector operations */
                double sum[6] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
                for (int n = 0; n < n_gauss; n++)
                    for (int r = 0; r < 6; r++)
                        sum[r] += Bt[i][6 * n + r] * DBt[j][6 * n + r];
                K[N_DOF * i + j] = (sum[0] + sum[1]) + (sum[2] + sum[3]) + (sum[4] + sum[5]);
            }
        for (int i = 0; i < N_DOF; i++)
            for (int j = 0; j < i; j++)
                K[N_DOF * i + j] = K[N_DOF * j + i];
        for (int s = 0; s < N_SLOT; s++)
            for (int u = 0; u < N_SLOT; u++)
                for (int m = 0; m < 3; m++)
                    K[N_DOF * (3 * s + m) + 3 * u + m] += Hg[s][u];
        for (int i = 0; i < N_DOF; i++)
            for (int j = 0; j < N_DOF; j++)
                K[N_DOF * i + j] -= kqa[i] * kqa[j] / kaa;
    }
    if (!isfinite(Pi))
        return FIN_ERR_NUMERIC;
    if (energy)
        *energy = Pi;
    if (alpha)
        *alpha = a_eas;
    if (info) {
        info->min_jacobian_ratio = min_ratio;
        info->eas_iterations = iterations + 1;
    }
    return FIN_OK;
}
