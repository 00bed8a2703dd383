/* strain.c: in-plane Green-Lagrange strain of a shell mid-surface (strain.h).
 *
 * At a parametric point of a linear triangle (xi, eta in [0, 1], X = X0 +
 * xi (X1 - X0) + eta (X2 - X0)) or a bilinear quad (xi, eta in [-1, 1],
 * nodes at (-1,-1), (1,-1), (1,1), (-1,1)):
 *   G_a = dX/dxi_a, g_a = dx/dxi_a                  covariant base vectors
 *   E_ab = (g_a . g_b - G_a . G_b) / 2               covariant surface strain
 *   e1 = G_1/|G_1|, n = G_1 x G_2 / |.|, e2 = n x e1  reference tangent frame
 *   J_ia = e_i . G_a,  E_ij = (J^-1)_ai E_ab (J^-1)_bj   (dX_i = J_ia dxi_a)
 * E1 >= E2 are the eigenvalues of the symmetric 2x2 E_ij (closed form), the
 * directions their eigenvectors mapped back to 3D (reference configuration),
 * area ratio |g_1 x g_2| / |G_1 x G_2|.  For a homogeneous deformation the
 * result is exact whatever the cell shape (the bilinear map's gradient is
 * the deformation gradient restricted to the tangent plane).
 *
 * Cells: reference cells with a collapsed tangent plane (|G_1 x G_2| <=
 * 1e-12 |G_1| |G_2|), quads whose corner normals turn against the centre
 * normal (a bow-tie or a folded-over quad: corner (G_1 x G_2) . centre < 0,
 * reference or current) and current cells collapsed to a line are errors
 * naming the cell.  A current cell whose normal flipped as a whole (a rigid
 * half turn) is legitimate and not an error.
 *
 * Nodes: per node a unit normal N (the sum of the reference area vectors of
 * its cells, normalized) and tangent frame t1 = the global axis least
 * aligned with N projected onto the tangent plane, t2 = N x t1.  Each cell's
 * centre tensor E_ij e_i (x) e_j is carried into the node's tangent plane by
 * the smallest rotation that takes the cell normal to N (Rodrigues; so a
 * tilted cell's in-plane tensor keeps its eigenvalues instead of being
 * foreshortened by a projection), its (t1, t2) components are averaged with
 * the cells' reference areas as weights, and the node's E1, E2 and
 * directions are the eigen pairs of that average, its area ratio the
 * area-weighted mean.  Nodes in no cell get 0.  Exact for homogeneous
 * deformations of flat meshes, and for a uniformly inflated sphere.
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#include "strain.h"

#include "geom.h"
#include "log.h"

#include <math.h>
#include <string.h>

enum { STRAIN_OK = 0, STRAIN_BAD_TYPE, STRAIN_DEGENERATE_REFERENCE, STRAIN_DEGENERATE_CURRENT };

/* Base vectors of cell (n = 3, 4 points) at (xi, eta). */
static void base_vectors(int n, const double *x, double xi, double eta, double *g1, double *g2)
{
    if (n == 3) {
        for (int k = 0; k < 3; k++) {
            g1[k] = x[3 + k] - x[k];
            g2[k] = x[6 + k] - x[k];
        }
        return;
    }
    /* dN/dxi = (-(1-eta), (1-eta), (1+eta), -(1+eta))/4, dN/deta = (-(1-xi), -(1+xi), (1+xi), (1-xi))/4 */
    double dxi[4] = {-(1 - eta), (1 - eta), (1 + eta), -(1 + eta)};
    double deta[4] = {-(1 - xi), -(1 + xi), (1 + xi), (1 - xi)};
    for (int k = 0; k < 3; k++) {
        g1[k] = 0.25 * (dxi[0] * x[k] + dxi[1] * x[3 + k] + dxi[2] * x[6 + k] + dxi[3] * x[9 + k]);
        g2[k] = 0.25 * (deta[0] * x[k] + deta[1] * x[3 + k] + deta[2] * x[6 + k] + deta[3] * x[9 + k]);
    }
}

/* Eigen pairs of a symmetric 2x2 [a b; b c]: values l1 >= l2, angle of the l1 eigenvector. */
static void eigen2(double a, double b, double c, double *l1, double *l2, double *angle)
{
    double m = 0.5 * (a + c), r = hypot(0.5 * (a - c), b);
    *l1 = m + r;
    *l2 = m - r;
    *angle = 0.5 * atan2(2 * b, a - c);
}

/* Strain tensor in the reference frame (e1, e2) plus everything of fin_surface_strain. */
static int strain_eval(int n, const double *reference, const double *current, double xi, double eta,
                       fin_surface_strain *out, double *tensor, double *e1, double *e2)
{
    if (n != 3 && n != 4)
        return STRAIN_BAD_TYPE;
    double G1[3], G2[3], g1[3], g2[3], N[3], n_cur[3];
    base_vectors(n, reference, xi, eta, G1, G2);
    base_vectors(n, current, xi, eta, g1, g2);
    fin_geom_cross(G1, G2, N);
    fin_geom_cross(g1, g2, n_cur);
    double areaG = fin_geom_norm(N), areag = fin_geom_norm(n_cur);
    if (!(areaG > 1e-12 * fin_geom_norm(G1) * fin_geom_norm(G2)))
        return STRAIN_DEGENERATE_REFERENCE;
    if (!(areag > 1e-12 * fin_geom_norm(g1) * fin_geom_norm(g2)))
        return STRAIN_DEGENERATE_CURRENT;
    double f1[3] = {G1[0], G1[1], G1[2]}, f2[3];
    fin_geom_normalize(f1);
    fin_geom_normalize(N);
    fin_geom_cross(N, f1, f2);
    double J[2][2] = {{fin_geom_dot(f1, G1), fin_geom_dot(f1, G2)},
                      {fin_geom_dot(f2, G1), fin_geom_dot(f2, G2)}};
    double det = J[0][0] * J[1][1] - J[0][1] * J[1][0];
    double K[2][2] = {{J[1][1] / det, -J[0][1] / det}, {-J[1][0] / det, J[0][0] / det}};
    const double *gv[2] = {g1, g2}, *Gv[2] = {G1, G2};
    double Ecov[2][2];
    for (int a = 0; a < 2; a++)
        for (int b = 0; b < 2; b++)
            Ecov[a][b] = 0.5 * (fin_geom_dot(gv[a], gv[b]) - fin_geom_dot(Gv[a], Gv[b]));
    double E[2][2];
    for (int i = 0; i < 2; i++)
        for (int j = 0; j < 2; j++) {
            double s = 0;
            for (int a = 0; a < 2; a++)
                for (int b = 0; b < 2; b++)
                    s += K[a][i] * Ecov[a][b] * K[b][j];
            E[i][j] = s;
        }
    double angle;
    eigen2(E[0][0], 0.5 * (E[0][1] + E[1][0]), E[1][1], &out->E1, &out->E2, &angle);
    double cs = cos(angle), sn = sin(angle);
    for (int k = 0; k < 3; k++) {
        out->direction1[k] = cs * f1[k] + sn * f2[k];
        out->direction2[k] = -sn * f1[k] + cs * f2[k];
    }
    out->area_ratio = areag / areaG;
    if (tensor) {
        tensor[0] = E[0][0];
        tensor[1] = 0.5 * (E[0][1] + E[1][0]);
        tensor[2] = E[1][1];
    }
    if (e1)
        memcpy(e1, f1, sizeof f1);
    if (e2)
        memcpy(e2, f2, sizeof f2);
    return STRAIN_OK;
}

static const char *strain_problem(int code)
{
    switch (code) {
    case STRAIN_BAD_TYPE: return "not a triangle or quad";
    case STRAIN_DEGENERATE_REFERENCE: return "degenerate reference cell (zero area or collinear points)";
    case STRAIN_DEGENERATE_CURRENT: return "current cell collapsed (zero area)";
    default: return "bad cell";
    }
}

int fin_strain_at(int n, const double *reference, const double *current, double xi, double eta,
                  fin_surface_strain *out)
{
    int code = strain_eval(n, reference, current, xi, eta, out, NULL, NULL, NULL);
    if (code != STRAIN_OK)
        return fin_error(code == STRAIN_DEGENERATE_CURRENT ? FIN_ERR_NUMERIC : FIN_ERR_INPUT,
                         "strain: %s", strain_problem(code));
    return FIN_OK;
}

/* Quad corner normals must agree with the centre normal (no bow-tie, no fold). */
static int quad_folded(const double *x)
{
    return fin_geom_quad_folded(x, x + 3, x + 6, x + 9);
}

/* 1 if the normal at one of the 2x2 Gauss points turns against the centre normal:
 * the fold reaches the points the shell is integrated at (a bow-tie, a deep fold). */
static int quad_folded_at_gauss_points(const double *x)
{
    static const double g = 0.57735026918962576451;
    double c1[3], c2[3], centre[3];
    base_vectors(4, x, 0, 0, c1, c2);
    fin_geom_cross(c1, c2, centre);
    if (fin_geom_dot(centre, centre) == 0)
        return 1;
    for (int q = 0; q < 4; q++) {
        double a[3], b[3], m[3];
        base_vectors(4, x, q == 1 || q == 2 ? g : -g, q >= 2 ? g : -g, a, b);
        fin_geom_cross(a, b, m);
        if (fin_geom_dot(m, centre) < 0)
            return 1;
    }
    return 0;
}

static double cell_reference_area(int n, const double *x, double *area_vector)
{
    if (n == 3)
        fin_geom_triangle_area_vector(x, x + 3, x + 6, area_vector);
    else
        fin_geom_quad_area_vector(x, x + 3, x + 6, x + 9, area_vector);
    return fin_geom_norm(area_vector);
}

/* Tangent frame at a node: t1 = the global axis least aligned with N, projected; t2 = N x t1. */
static void node_frame(const double *N, double *t1, double *t2)
{
    int axis = 0;
    for (int d = 1; d < 3; d++)
        if (fabs(N[d]) < fabs(N[axis]))
            axis = d;
    double e[3] = {0, 0, 0};
    e[axis] = 1;
    double en = fin_geom_dot(e, N);
    for (int d = 0; d < 3; d++)
        t1[d] = e[d] - en * N[d];
    fin_geom_normalize(t1);
    fin_geom_cross(N, t1, t2);
}

/*
 * Map a node tangent vector @p t (in place) into the cell's tangent plane by
 * the smallest rotation R taking the cell normal a to the node normal b:
 * t <- R^T t = t - v x t + v x (v x t) / (1 + a.b), v = a x b (Rodrigues).
 * Opposite normals (a.b <= -0.99) keep t (then the tensor is projected).
 */
static void rotate_to_cell(const double *b, const double *a, double *t)
{
    double c = fin_geom_dot(a, b);
    if (c <= -0.99)
        return;
    double v[3], vt[3], vvt[3];
    fin_geom_cross(a, b, v);
    fin_geom_cross(v, t, vt);
    fin_geom_cross(v, vt, vvt);
    for (int k = 0; k < 3; k++)
        t[k] = t[k] - vt[k] + vvt[k] / (1 + c);
}

int fin_strain_mesh(fin_mesh *mesh, const double *current)
{
    int status = FIN_OK;
    size_t nc = mesh->n_cells, np = mesh->n_points;
    double *tensor3 = NULL, *node_sum = NULL, *normals = NULL;
    fin_array *cE1, *cE2, *cAR, *cD1, *cD2, *cG1, *cG2, *cFold, *pE1, *pE2, *pAR, *pD1, *pD2;
    FIN_TRY(fin_mesh_add_cell_array(mesh, "E1", FIN_ARRAY_REAL, 1, &cE1));
    FIN_TRY(fin_mesh_add_cell_array(mesh, "E2", FIN_ARRAY_REAL, 1, &cE2));
    FIN_TRY(fin_mesh_add_cell_array(mesh, "area_ratio", FIN_ARRAY_REAL, 1, &cAR));
    FIN_TRY(fin_mesh_add_cell_array(mesh, "E1_direction", FIN_ARRAY_REAL, 3, &cD1));
    FIN_TRY(fin_mesh_add_cell_array(mesh, "E2_direction", FIN_ARRAY_REAL, 3, &cD2));
    FIN_TRY(fin_mesh_add_cell_array(mesh, "E1_gauss", FIN_ARRAY_REAL, 4, &cG1));
    FIN_TRY(fin_mesh_add_cell_array(mesh, "E2_gauss", FIN_ARRAY_REAL, 4, &cG2));
    FIN_TRY(fin_mesh_add_cell_array(mesh, "folded", FIN_ARRAY_INT, 1, &cFold));
    memset(cFold->ints, 0, nc * sizeof *cFold->ints);
    size_t folded = 0, folded_gauss = 0, first_folded = 0;
    FIN_TRY(fin_mesh_add_point_array(mesh, "E1", FIN_ARRAY_REAL, 1, &pE1));
    FIN_TRY(fin_mesh_add_point_array(mesh, "E2", FIN_ARRAY_REAL, 1, &pE2));
    FIN_TRY(fin_mesh_add_point_array(mesh, "area_ratio", FIN_ARRAY_REAL, 1, &pAR));
    FIN_TRY(fin_mesh_add_point_array(mesh, "E1_direction", FIN_ARRAY_REAL, 3, &pD1));
    FIN_TRY(fin_mesh_add_point_array(mesh, "E2_direction", FIN_ARRAY_REAL, 3, &pD2));
    tensor3 = fin_calloc(nc ? 9 * nc : 1, sizeof *tensor3);
    node_sum = fin_calloc(np ? 5 * np : 1, sizeof *node_sum); /* weight, M11, M12, M22, ratio */
    normals = fin_calloc(np ? 3 * np : 1, sizeof *normals);
    if (!tensor3 || !node_sum || !normals) {
        status = fin_error(FIN_ERR_MEMORY, "out of memory computing strain of %zu cells", nc);
        goto cleanup;
    }
    static const double g = 0.57735026918962576451; /* 1/sqrt(3) */
    static const double gauss[4][2] = {{-g, -g}, {g, -g}, {g, g}, {-g, g}};
    for (size_t c = 0; c < nc; c++) {
        int n = (int)fin_mesh_cell_size(mesh, c);
        const int64_t *ids = fin_mesh_cell_points(mesh, c);
        double X[12], x[12];
        if (n != 3 && n != 4) {
            status = fin_error(FIN_ERR_INPUT, "strain: cell %zu: %d points (triangles and quads only)", c, n);
            goto cleanup;
        }
        for (int k = 0; k < n; k++)
            for (int d = 0; d < 3; d++) {
                X[3 * k + d] = mesh->points[3 * ids[k] + d];
                x[3 * k + d] = current[3 * ids[k] + d];
                if (!isfinite(x[3 * k + d])) {
                    status = fin_error(FIN_ERR_INPUT, "strain: point %lld: current position is not finite",
                                       (long long)ids[k]);
                    goto cleanup;
                }
            }
        if (n == 4 && quad_folded(X)) {
            status = fin_error(FIN_ERR_INPUT, "strain: cell %zu: reference quad is folded or a bow-tie", c);
            goto cleanup;
        }
        /* a current quad folded at a corner (1) or at a Gauss point (2): its metric, and so
         * its strain, is defined wherever it has not collapsed (checked below); flag it */
        if (n == 4 && quad_folded(x)) {
            int at_gauss = quad_folded_at_gauss_points(x);
            cFold->ints[c] = at_gauss ? 2 : 1;
            folded_gauss += (size_t)at_gauss;
            if (folded++ == 0)
                first_folded = c;
        }
        fin_surface_strain s;
        double T[3], f1[3], f2[3];
        double xi0 = n == 3 ? 1.0 / 3.0 : 0.0;
        int code = strain_eval(n, X, x, xi0, xi0, &s, T, f1, f2);
        if (code != STRAIN_OK) {
            status = fin_error(code == STRAIN_DEGENERATE_CURRENT ? FIN_ERR_NUMERIC : FIN_ERR_INPUT,
                               "strain: cell %zu: %s", c, strain_problem(code));
            goto cleanup;
        }
        cE1->reals[c] = s.E1;
        cE2->reals[c] = s.E2;
        cAR->reals[c] = s.area_ratio;
        memcpy(cD1->reals + 3 * c, s.direction1, sizeof s.direction1);
        memcpy(cD2->reals + 3 * c, s.direction2, sizeof s.direction2);
        for (int q = 0; q < 4; q++) {
            fin_surface_strain sg = s;
            if (n == 4) {
                code = strain_eval(4, X, x, gauss[q][0], gauss[q][1], &sg, NULL, NULL, NULL);
                if (code != STRAIN_OK) {
                    status = fin_error(code == STRAIN_DEGENERATE_CURRENT ? FIN_ERR_NUMERIC : FIN_ERR_INPUT,
                                       "strain: cell %zu: Gauss point %d: %s", c, q + 1, strain_problem(code));
                    goto cleanup;
                }
            }
            cG1->reals[4 * c + (size_t)q] = sg.E1;
            cG2->reals[4 * c + (size_t)q] = sg.E2;
        }
        /* 3D tensor T11 f1 f1 + T12 (f1 f2 + f2 f1) + T22 f2 f2 */
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++)
                tensor3[9 * c + 3 * (size_t)i + (size_t)j] =
                    T[0] * f1[i] * f1[j] + T[1] * (f1[i] * f2[j] + f2[i] * f1[j]) + T[2] * f2[i] * f2[j];
        double av[3];
        cell_reference_area(n, X, av);
        for (int k = 0; k < n; k++)
            for (int d = 0; d < 3; d++)
                normals[3 * ids[k] + d] += av[d];
    }
    /* nodal frames */
    for (size_t p = 0; p < np; p++)
        fin_geom_normalize(normals + 3 * p);
    for (size_t c = 0; c < nc; c++) {
        int n = (int)fin_mesh_cell_size(mesh, c);
        const int64_t *ids = fin_mesh_cell_points(mesh, c);
        double X[12], av[3];
        for (int k = 0; k < n; k++)
            memcpy(X + 3 * k, mesh->points + 3 * ids[k], 3 * sizeof(double));
        cell_reference_area(n, X, av);
        for (int k = 0; k < n; k++) {
            double *Np = normals + 3 * ids[k];
            if (fin_geom_dot(Np, Np) == 0) { /* opposite normals cancelled: use this cell's */
                memcpy(Np, av, sizeof av);
                fin_geom_normalize(Np);
            }
        }
    }
    for (size_t c = 0; c < nc; c++) {
        int n = (int)fin_mesh_cell_size(mesh, c);
        const int64_t *ids = fin_mesh_cell_points(mesh, c);
        double X[12], av[3];
        for (int k = 0; k < n; k++)
            memcpy(X + 3 * k, mesh->points + 3 * ids[k], 3 * sizeof(double));
        double w = cell_reference_area(n, X, av);
        fin_geom_normalize(av); /* the cell's normal (that of its centre frame) */
        const double *T = tensor3 + 9 * c;
        for (int k = 0; k < n; k++) {
            size_t p = (size_t)ids[k];
            double t1[3], t2[3];
            node_frame(normals + 3 * p, t1, t2);
            rotate_to_cell(normals + 3 * p, av, t1);
            rotate_to_cell(normals + 3 * p, av, t2);
            double Tt1[3], Tt2[3];
            for (int i = 0; i < 3; i++) {
                Tt1[i] = T[3 * i] * t1[0] + T[3 * i + 1] * t1[1] + T[3 * i + 2] * t1[2];
                Tt2[i] = T[3 * i] * t2[0] + T[3 * i + 1] * t2[1] + T[3 * i + 2] * t2[2];
            }
            double *sum = node_sum + 5 * p;
            sum[0] += w;
            sum[1] += w * fin_geom_dot(t1, Tt1);
            sum[2] += w * fin_geom_dot(t1, Tt2);
            sum[3] += w * fin_geom_dot(t2, Tt2);
            sum[4] += w * cAR->reals[c];
        }
    }
    for (size_t p = 0; p < np; p++) {
        double *sum = node_sum + 5 * p;
        if (!(sum[0] > 0))
            continue;
        double l1, l2, angle;
        eigen2(sum[1] / sum[0], sum[2] / sum[0], sum[3] / sum[0], &l1, &l2, &angle);
        pE1->reals[p] = l1;
        pE2->reals[p] = l2;
        pAR->reals[p] = sum[4] / sum[0];
        /* rebuild the node frame (same construction as above) for the directions */
        double t1[3], t2[3];
        node_frame(normals + 3 * p, t1, t2);
        double cs = cos(angle), sn = sin(angle);
        for (int d = 0; d < 3; d++) {
            pD1->reals[3 * p + (size_t)d] = cs * t1[d] + sn * t2[d];
            pD2->reals[3 * p + (size_t)d] = -sn * t1[d] + cs * t2[d];
        }
    }
    if (folded)
        fin_warning("strain: %zu current quad%s folded (%zu of them at a Gauss point, the rest at a corner "
                    "only; first: cell %zu); their strains are written and flagged in cell array \"folded\" "
                    "(1 corner, 2 Gauss point)",
                    folded, folded == 1 ? " is" : "s are", folded_gauss, first_folded);
cleanup:
    fin_free(tensor3);
    fin_free(node_sum);
    fin_free(normals);
    return status;
}
