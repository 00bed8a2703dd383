/* mesh_gen.h: small structured meshes for the solver tests.
 *
 * test_mesh_strip: nx x ny quads on [0, L] x [0, b] (normal +z).
 * test_mesh_disc: O-grid quad disc of radius R: an n x n inner square of
 * half-size 0.5 R and m rings blended from the square to the circle;
 * n^2 + 4 n m quads (24, 15 -> 2016; 48, 30 -> 8064).  Normal +z, or -z with
 * flip.  Point array "annulus" = 1 on the rim.
 */
#ifndef MESH_GEN_H
#define MESH_GEN_H

#include "mesh.h"

#include <math.h>
#include <stdlib.h>

static inline int test_mesh_strip(double L, double b, int nx, int ny, fin_mesh **out)
{
    fin_mesh *mesh = NULL;
    int status = fin_mesh_create(&mesh);
    if (status)
        return status;
    size_t np = (size_t)(nx + 1) * (size_t)(ny + 1);
    double *xyz = calloc(3 * np, sizeof *xyz);
    for (int i = 0; i <= nx; i++)
        for (int j = 0; j <= ny; j++) {
            size_t a = (size_t)i * (size_t)(ny + 1) + (size_t)j;
            xyz[3 * a] = L * i / nx;
            xyz[3 * a + 1] = b * j / ny;
        }
    status = fin_mesh_set_points(mesh, np, xyz);
    free(xyz);
    for (int i = 0; i < nx && !status; i++)
        for (int j = 0; j < ny && !status; j++) {
            int64_t a = (int64_t)i * (ny + 1) + j;
            int64_t ids[4] = {a, a + ny + 1, a + ny + 2, a + 1};
            status = fin_mesh_add_cell(mesh, FIN_CELL_QUAD, 4, ids);
        }
    if (status)
        fin_mesh_destroy(&mesh);
    *out = mesh;
    return status;
}

static inline int test_mesh_disc(double R, int n, int m, int flip, fin_mesh **out)
{
    fin_mesh *mesh = NULL;
    int status = fin_mesh_create(&mesh);
    if (status)
        return status;
    double a = 0.5 * R;
    size_t n_inner = (size_t)(n + 1) * (size_t)(n + 1), n_loop = 4 * (size_t)n;
    size_t np = n_inner + (size_t)m * n_loop;
    double *xyz = calloc(3 * np, sizeof *xyz);
    int64_t *loop = calloc(n_loop, sizeof *loop);
    for (int i = 0; i <= n; i++)
        for (int j = 0; j <= n; j++) {
            size_t p = (size_t)j * (size_t)(n + 1) + (size_t)i;
            xyz[3 * p] = -a + 2.0 * a * i / n;
            xyz[3 * p + 1] = -a + 2.0 * a * j / n;
        }
    /* boundary loop of the square, counter-clockwise from (-a, -a) */
    for (int k = 0; k < n; k++) {
        loop[k] = k;                                        /* bottom, i = k, j = 0 */
        loop[n + k] = (int64_t)k * (n + 1) + n;             /* right, i = n, j = k */
        loop[2 * n + k] = (int64_t)n * (n + 1) + (n - k);   /* top, j = n, i = n - k */
        loop[3 * n + k] = (int64_t)(n - k) * (n + 1);       /* left, i = 0, j = n - k */
    }
    for (int r = 1; r <= m; r++)
        for (size_t b = 0; b < n_loop; b++) {
            const double *p = xyz + 3 * loop[b];
            double len = sqrt(p[0] * p[0] + p[1] * p[1]), s = (double)r / m;
            size_t q = n_inner + (size_t)(r - 1) * n_loop + b;
            xyz[3 * q] = (1.0 - s) * p[0] + s * R * p[0] / len;
            xyz[3 * q + 1] = (1.0 - s) * p[1] + s * R * p[1] / len;
        }
    status = fin_mesh_set_points(mesh, np, xyz);
    for (int j = 0; j < n && !status; j++)
        for (int i = 0; i < n && !status; i++) {
            int64_t p = (int64_t)j * (n + 1) + i;
            int64_t ids[4] = {p, p + 1, p + n + 2, p + n + 1};
            if (flip) {
                int64_t t = ids[1];
                ids[1] = ids[3];
                ids[3] = t;
            }
            status = fin_mesh_add_cell(mesh, FIN_CELL_QUAD, 4, ids);
        }
    for (int r = 0; r < m && !status; r++)
        for (size_t b = 0; b < n_loop && !status; b++) {
            size_t b1 = (b + 1) % n_loop;
            int64_t in0 = r == 0 ? loop[b] : (int64_t)(n_inner + (size_t)(r - 1) * n_loop + b);
            int64_t in1 = r == 0 ? loop[b1] : (int64_t)(n_inner + (size_t)(r - 1) * n_loop + b1);
            int64_t out0 = (int64_t)(n_inner + (size_t)r * n_loop + b);
            int64_t out1 = (int64_t)(n_inner + (size_t)r * n_loop + b1);
            int64_t ids[4] = {in0, out0, out1, in1};
            if (flip) {
                int64_t t = ids[1];
                ids[1] = ids[3];
                ids[3] = t;
            }
            status = fin_mesh_add_cell(mesh, FIN_CELL_QUAD, 4, ids);
        }
    fin_array *rim = NULL;
    if (!status)
        status = fin_mesh_add_point_array(mesh, "annulus", FIN_ARRAY_INT, 1, &rim);
    if (!status)
        for (size_t b = 0; b < n_loop; b++)
            rim->ints[n_inner + (size_t)(m - 1) * n_loop + b] = 1;
    free(xyz);
    free(loop);
    if (status)
        fin_mesh_destroy(&mesh);
    *out = mesh;
    return status;
}

/* Octant (x, y, z >= 0) of a sphere of radius R from the three cube faces
 * x = 1, y = 1, z = 1 (each n x n, gnomonic-like: cube point normalized),
 * merged along shared edges; cells oriented with outward normals. */
static inline int test_mesh_sphere_octant(double R, int n, fin_mesh **out)
{
    fin_mesh *mesh = NULL;
    int status = fin_mesh_create(&mesh);
    if (status)
        return status;
    size_t per = (size_t)(n + 1) * (size_t)(n + 1), np = 0;
    double *xyz = calloc(3 * 3 * per, sizeof *xyz);
    int64_t *id = calloc(3 * per, sizeof *id);
    for (int f = 0; f < 3; f++)
        for (int j = 0; j <= n; j++)
            for (int i = 0; i <= n; i++) {
                double u = (double)i / n, v = (double)j / n, c[3];
                /* face f: axis f is 1; (u, v) on the next two axes, cyclic: outward orientation */
                c[f] = 1.0;
                c[(f + 1) % 3] = u;
                c[(f + 2) % 3] = v;
                double len = sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
                for (int k = 0; k < 3; k++)
                    c[k] *= R / len;
                size_t found = np;
                for (size_t q = 0; q < np; q++)
                    if (fabs(xyz[3 * q] - c[0]) + fabs(xyz[3 * q + 1] - c[1]) +
                            fabs(xyz[3 * q + 2] - c[2]) < 1e-9 * R) {
                        found = q;
                        break;
                    }
                if (found == np) {
                    for (int k = 0; k < 3; k++)
                        xyz[3 * np + (size_t)k] = c[k];
                    np++;
                }
                id[(size_t)f * per + (size_t)j * (size_t)(n + 1) + (size_t)i] = (int64_t)found;
            }
    status = fin_mesh_set_points(mesh, np, xyz);
    for (int f = 0; f < 3 && !status; f++)
        for (int j = 0; j < n && !status; j++)
            for (int i = 0; i < n && !status; i++) {
                const int64_t *g = id + (size_t)f * per;
                size_t p = (size_t)j * (size_t)(n + 1) + (size_t)i;
                int64_t ids[4] = {g[p], g[p + 1], g[p + (size_t)n + 2], g[p + (size_t)n + 1]};
                status = fin_mesh_add_cell(mesh, FIN_CELL_QUAD, 4, ids);
            }
    free(xyz);
    free(id);
    if (status)
        fin_mesh_destroy(&mesh);
    *out = mesh;
    return status;
}

#endif
