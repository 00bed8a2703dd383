/* geom.c: geometry kernels (normals, areas, closest points, ray hits, planes).
 *
 * Closest point on a triangle: Ericson (2005), section 5.1.5.  The point is
 * classified against the Voronoi regions of the vertices (two dot products
 * each), the edges (a 2x2 determinant each) and the face; the barycentrics
 * follow from the same dot products.  A triangle whose area is negligible
 * against its edge lengths (|ab x ac|^2 <= 1e-24 |ab|^2 |ac|^2) is treated
 * as its three edges (closest point of three segments), which avoids the
 * 0/0 of the face region.
 *
 * Ray hits: Moller & Trumbore (1997) without back-face culling; see geom.h
 * for the edge slack.  Best-fit plane: eigenvector of the smallest
 * eigenvalue of the 3x3 scatter matrix by cyclic Jacobi rotations (Golub &
 * Van Loan, Matrix Computations, section 8.5), which converge quadratically
 * and are accurate for the small eigenvalue we want.
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#include "geom.h"

#include "log.h"

#include <math.h>

double fin_geom_norm(const double *a)
{
    return sqrt(fin_geom_dot(a, a));
}

double fin_geom_normalize(double *a)
{
    double length = fin_geom_norm(a);
    if (length > 0) {
        a[0] /= length;
        a[1] /= length;
        a[2] /= length;
    }
    return length;
}

void fin_geom_triangle_area_vector(const double *a, const double *b, const double *c, double *out)
{
    double ab[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    double ac[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    fin_geom_cross(ab, ac, out);
    out[0] *= 0.5;
    out[1] *= 0.5;
    out[2] *= 0.5;
}

double fin_geom_triangle_area(const double *a, const double *b, const double *c)
{
    double v[3];
    fin_geom_triangle_area_vector(a, b, c, v);
    return fin_geom_norm(v);
}

double fin_geom_triangle_normal(const double *a, const double *b, const double *c, double *normal)
{
    fin_geom_triangle_area_vector(a, b, c, normal);
    double twice = 2.0 * fin_geom_normalize(normal);
    if (twice == 0)
        normal[0] = normal[1] = normal[2] = 0;
    return 0.5 * twice;
}

void fin_geom_triangle_centroid(const double *a, const double *b, const double *c, double *out)
{
    for (int k = 0; k < 3; k++)
        out[k] = (a[k] + b[k] + c[k]) / 3.0;
}

void fin_geom_quad_area_vector(const double *a, const double *b, const double *c, const double *d,
                               double *out)
{
    double ac[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    double bd[3] = {d[0] - b[0], d[1] - b[1], d[2] - b[2]};
    fin_geom_cross(ac, bd, out);
    out[0] *= 0.5;
    out[1] *= 0.5;
    out[2] *= 0.5;
}

double fin_geom_quad_area(const double *a, const double *b, const double *c, const double *d)
{
    double v[3];
    fin_geom_quad_area_vector(a, b, c, d, v);
    return fin_geom_norm(v);
}

double fin_geom_quad_normal(const double *a, const double *b, const double *c, const double *d,
                            double *normal)
{
    fin_geom_quad_area_vector(a, b, c, d, normal);
    double area = fin_geom_normalize(normal);
    if (area == 0)
        normal[0] = normal[1] = normal[2] = 0;
    return area;
}

int fin_geom_quad_folded(const double *a, const double *b, const double *c, const double *d)
{
    const double *x[4] = {a, b, c, d};
    double centre[3];
    fin_geom_quad_area_vector(a, b, c, d, centre);
    if (fin_geom_dot(centre, centre) == 0)
        return 1; /* no normal at the centre: a symmetric bow-tie, or a collapsed cell */
    for (int k = 0; k < 4; k++) {
        const double *p = x[k], *next = x[(k + 1) % 4], *previous = x[(k + 3) % 4];
        double e1[3], e2[3], m[3];
        for (int j = 0; j < 3; j++) {
            e1[j] = next[j] - p[j];
            e2[j] = previous[j] - p[j];
        }
        fin_geom_cross(e1, e2, m);
        if (fin_geom_dot(m, centre) < 0)
            return 1;
    }
    return 0;
}

void fin_geom_quad_centroid(const double *a, const double *b, const double *c, const double *d,
                            double *out)
{
    for (int k = 0; k < 3; k++)
        out[k] = 0.25 * (a[k] + b[k] + c[k] + d[k]);
}

/* Closest point parameter of segment a + s (b - a), s in [0, 1]. */
static double segment_parameter(const double *p, const double *a, const double *b)
{
    double ab[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    double ap[3] = {p[0] - a[0], p[1] - a[1], p[2] - a[2]};
    double len2 = fin_geom_dot(ab, ab);
    if (!(len2 > 0))
        return 0;
    double s = fin_geom_dot(ap, ab) / len2;
    return s < 0 ? 0 : (s > 1 ? 1 : s);
}

/* Degenerate triangle: best of the three edges. */
static void closest_on_edges(const double *p, const double *a, const double *b, const double *c,
                             double *bary)
{
    const double *v[3] = {a, b, c};
    double best = INFINITY;
    for (int e = 0; e < 3; e++) {
        const double *s0 = v[e], *s1 = v[(e + 1) % 3];
        double s = segment_parameter(p, s0, s1);
        double q[3];
        for (int k = 0; k < 3; k++)
            q[k] = s0[k] + s * (s1[k] - s0[k]);
        double d2 = fin_geom_distance2(p, q);
        if (d2 < best) {
            best = d2;
            double w[3] = {0, 0, 0};
            w[e] = 1 - s;
            w[(e + 1) % 3] = s;
            bary[0] = w[0];
            bary[1] = w[1];
            bary[2] = w[2];
        }
    }
}

double fin_geom_closest_point_triangle(const double *p, const double *a, const double *b,
                                       const double *c, double *closest, double *bary)
{
    double ab[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    double ac[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    double ap[3] = {p[0] - a[0], p[1] - a[1], p[2] - a[2]};
    double w[3] = {1, 0, 0};
    double n[3];
    fin_geom_cross(ab, ac, n);
    double ab2 = fin_geom_dot(ab, ab), ac2 = fin_geom_dot(ac, ac);
    if (!(fin_geom_dot(n, n) > 1e-24 * ab2 * ac2) || ab2 == 0 || ac2 == 0) {
        closest_on_edges(p, a, b, c, w);
        goto done;
    }
    double d1 = fin_geom_dot(ab, ap), d2 = fin_geom_dot(ac, ap);
    if (d1 <= 0 && d2 <= 0) { /* vertex a */
        w[0] = 1, w[1] = 0, w[2] = 0;
        goto done;
    }
    double bp[3] = {p[0] - b[0], p[1] - b[1], p[2] - b[2]};
    double d3 = fin_geom_dot(ab, bp), d4 = fin_geom_dot(ac, bp);
    if (d3 >= 0 && d4 <= d3) { /* vertex b */
        w[0] = 0, w[1] = 1, w[2] = 0;
        goto done;
    }
    double vc = d1 * d4 - d3 * d2;
    if (vc <= 0 && d1 >= 0 && d3 <= 0) { /* edge ab */
        double s = d1 / (d1 - d3);
        w[0] = 1 - s, w[1] = s, w[2] = 0;
        goto done;
    }
    double cp[3] = {p[0] - c[0], p[1] - c[1], p[2] - c[2]};
    double d5 = fin_geom_dot(ab, cp), d6 = fin_geom_dot(ac, cp);
    if (d6 >= 0 && d5 <= d6) { /* vertex c */
        w[0] = 0, w[1] = 0, w[2] = 1;
        goto done;
    }
    double vb = d5 * d2 - d1 * d6;
    if (vb <= 0 && d2 >= 0 && d6 <= 0) { /* edge ac */
        double s = d2 / (d2 - d6);
        w[0] = 1 - s, w[1] = 0, w[2] = s;
        goto done;
    }
    double va = d3 * d6 - d5 * d4;
    if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) { /* edge bc */
        double s = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        w[0] = 0, w[1] = 1 - s, w[2] = s;
        goto done;
    }
    { /* face */
        double denom = 1.0 / (va + vb + vc);
        double v = vb * denom, t = vc * denom;
        w[0] = 1 - v - t, w[1] = v, w[2] = t;
    }
done:;
    double q[3];
    for (int k = 0; k < 3; k++)
        q[k] = w[0] * a[k] + w[1] * b[k] + w[2] * c[k];
    if (closest) {
        closest[0] = q[0];
        closest[1] = q[1];
        closest[2] = q[2];
    }
    if (bary) {
        bary[0] = w[0];
        bary[1] = w[1];
        bary[2] = w[2];
    }
    return fin_geom_distance2(p, q);
}

int fin_geom_ray_triangle(const double *origin, const double *dir, const double *a,
                          const double *b, const double *c, fin_geom_hit *hit)
{
    double e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    double e2[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    double pvec[3];
    fin_geom_cross(dir, e2, pvec);
    double det = fin_geom_dot(e1, pvec);
    double scale = fin_geom_norm(dir) * fin_geom_norm(e1) * fin_geom_norm(e2);
    if (!(fabs(det) > 1e-14 * scale))
        return 0;
    double inv = 1.0 / det;
    double tvec[3] = {origin[0] - a[0], origin[1] - a[1], origin[2] - a[2]};
    double u = fin_geom_dot(tvec, pvec) * inv;
    if (u < -FIN_GEOM_EDGE_EPS || u > 1 + FIN_GEOM_EDGE_EPS)
        return 0;
    double qvec[3];
    fin_geom_cross(tvec, e1, qvec);
    double v = fin_geom_dot(dir, qvec) * inv;
    if (v < -FIN_GEOM_EDGE_EPS || u + v > 1 + FIN_GEOM_EDGE_EPS)
        return 0;
    double t = fin_geom_dot(e2, qvec) * inv;
    if (!isfinite(t))
        return 0;
    /* clamp into the triangle */
    if (u < 0)
        u = 0;
    if (v < 0)
        v = 0;
    if (u + v > 1) {
        double s = u + v;
        u /= s;
        v /= s;
    }
    hit->t = t;
    hit->u = 1 - u - v;
    hit->v = u;
    hit->w = v;
    return 1;
}

void fin_geom_symmetric_eigen3(const double *matrix, double *values, double *vectors)
{
    double m[3][3], v[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            m[i][j] = 0.5 * (matrix[3 * i + j] + matrix[3 * j + i]);
    for (int sweep = 0; sweep < 50; sweep++) {
        double off = fabs(m[0][1]) + fabs(m[0][2]) + fabs(m[1][2]);
        double diag = fabs(m[0][0]) + fabs(m[1][1]) + fabs(m[2][2]);
        if (off <= 1e-300 || off <= 1e-17 * diag)
            break;
        for (int p = 0; p < 2; p++)
            for (int q = p + 1; q < 3; q++) {
                if (m[p][q] == 0)
                    continue;
                double theta = (m[q][q] - m[p][p]) / (2 * m[p][q]);
                double t = (theta >= 0 ? 1.0 : -1.0) / (fabs(theta) + sqrt(theta * theta + 1));
                double cs = 1 / sqrt(t * t + 1), sn = t * cs;
                for (int k = 0; k < 3; k++) { /* m = m J (columns p, q) */
                    double mkp = m[k][p], mkq = m[k][q];
                    m[k][p] = cs * mkp - sn * mkq;
                    m[k][q] = sn * mkp + cs * mkq;
                }
                for (int k = 0; k < 3; k++) { /* m = J^T m (rows p, q) */
                    double mpk = m[p][k], mqk = m[q][k];
                    m[p][k] = cs * mpk - sn * mqk;
                    m[q][k] = sn * mpk + cs * mqk;
                }
                for (int k = 0; k < 3; k++) { /* v = v J */
                    double vkp = v[k][p], vkq = v[k][q];
                    v[k][p] = cs * vkp - sn * vkq;
                    v[k][q] = sn * vkp + cs * vkq;
                }
            }
    }
    int order[3] = {0, 1, 2};
    for (int i = 0; i < 2; i++)
        for (int j = i + 1; j < 3; j++)
            if (m[order[j]][order[j]] < m[order[i]][order[i]]) {
                int t = order[i];
                order[i] = order[j];
                order[j] = t;
            }
    for (int k = 0; k < 3; k++) {
        values[k] = m[order[k]][order[k]];
        for (int i = 0; i < 3; i++)
            vectors[3 * k + i] = v[i][order[k]];
        fin_geom_normalize(vectors + 3 * k);
    }
}

int fin_geom_best_fit_plane(size_t n, const double *points, double *centroid, double *normal)
{
    if (n < 3)
        return fin_error(FIN_ERR_INPUT, "best-fit plane: %zu points (at least 3 needed)", n);
    double c[3] = {0, 0, 0};
    for (size_t i = 0; i < n; i++)
        for (int k = 0; k < 3; k++)
            c[k] += points[3 * i + k];
    for (int k = 0; k < 3; k++)
        c[k] /= (double)n;
    double s[9] = {0};
    for (size_t i = 0; i < n; i++) {
        double d[3] = {points[3 * i] - c[0], points[3 * i + 1] - c[1], points[3 * i + 2] - c[2]};
        for (int r = 0; r < 3; r++)
            for (int q = 0; q < 3; q++)
                s[3 * r + q] += d[r] * d[q];
    }
    if (!(s[0] + s[4] + s[8] > 0))
        return fin_error(FIN_ERR_INPUT, "best-fit plane: all %zu points coincide", n);
    double values[3], vectors[9];
    fin_geom_symmetric_eigen3(s, values, vectors);
    int largest = 0;
    for (int k = 1; k < 3; k++)
        if (fabs(vectors[k]) > fabs(vectors[largest]))
            largest = k;
    double sign = vectors[largest] < 0 ? -1.0 : 1.0;
    for (int k = 0; k < 3; k++) {
        centroid[k] = c[k];
        normal[k] = sign * vectors[k];
    }
    return FIN_OK;
}
