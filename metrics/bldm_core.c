/* bldm_core.c: BLDM (paper Appendix A, as its text defines it) and
 * point-to-surface distances; see bldm_core.h for the definition and the
 * decisions on ties, cells and unused nodes.
 *
 * Cost: kd-trees over the nodes of both surfaces and BVHs over the triangles
 * of both, O((N + M) log(N + M)); then one nearest-node and one
 * nearest-point query per node of each surface, in parallel (OpenMP), and
 * an O(M) serial pass that gathers d_B-Max.  The queries return exactly what
 * brute-force loops return (bvh.h), so the result equals the O(N M)
 * definition.
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#include "bldm_core.h"

#include "bvh.h"
#include "geom.h"
#include "log.h"

#include <math.h>
#include <omp.h>
#include <string.h>
#include <time.h>

static double cpu_seconds(void)
{
    struct timespec now;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &now);
    return (double)now.tv_sec + 1e-9 * (double)now.tv_nsec;
}

void fin_bldm_result_free(fin_bldm_result *r)
{
    fin_free(r->bldm);
    fin_free(r->d_forward);
    fin_free(r->d_backward);
    fin_free(r->distance_to_target);
    fin_free(r->forward_node);
    fin_free(r->forward_cell);
    fin_free(r->fe_used);
    fin_free(r->distance_to_fe);
    fin_free(r->backward_node);
    fin_free(r->target_used);
    memset(r, 0, sizeof *r);
}

static int check_surface(const fin_mesh *mesh, const double *x, const char *which)
{
    if (mesh->n_points == 0 || mesh->n_cells == 0)
        return fin_error(FIN_ERR_INPUT, "%s: empty surface (%zu points, %zu cells)", which,
                         mesh->n_points, mesh->n_cells);
    for (size_t c = 0; c < mesh->n_cells; c++) {
        size_t n = fin_mesh_cell_size(mesh, c);
        if (n != 3 && n != 4)
            return fin_error(FIN_ERR_INPUT, "%s: cell %zu has %zu points (triangles and quads only)",
                             which, c, n);
    }
    for (size_t i = 0; i < 3 * mesh->n_points; i++)
        if (!isfinite(x[i]))
            return fin_error(FIN_ERR_INPUT, "%s: node %zu: position is not finite", which, i / 3);
    return FIN_OK;
}

/* Centroid and unit normal of original cell @p c; returns its area (0: degenerate). */
static double cell_geometry(const fin_mesh *mesh, const double *x, size_t c, double *centroid,
                            double *normal)
{
    const int64_t *ids = fin_mesh_cell_points(mesh, c);
    const double *a = x + 3 * ids[0], *b = x + 3 * ids[1], *cc = x + 3 * ids[2];
    if (fin_mesh_cell_size(mesh, c) == 3) {
        fin_geom_triangle_centroid(a, b, cc, centroid);
        return fin_geom_triangle_normal(a, b, cc, normal);
    }
    const double *d = x + 3 * ids[3];
    fin_geom_quad_centroid(a, b, cc, d, centroid);
    return fin_geom_quad_normal(a, b, cc, d, normal);
}

static int alloc_result(fin_bldm_result *r, size_t n_fe, size_t n_target)
{
    memset(r, 0, sizeof *r);
    r->n_fe = n_fe;
    r->n_target = n_target;
    r->bldm = fin_calloc(n_fe, sizeof(double));
    r->d_forward = fin_calloc(n_fe, sizeof(double));
    r->d_backward = fin_calloc(n_fe, sizeof(double));
    r->distance_to_target = fin_calloc(n_fe, sizeof(double));
    r->forward_node = fin_calloc(n_fe, sizeof(int64_t));
    r->forward_cell = fin_calloc(n_fe, sizeof(int64_t));
    r->fe_used = fin_calloc(n_fe, 1);
    r->distance_to_fe = fin_calloc(n_target, sizeof(double));
    r->backward_node = fin_calloc(n_target, sizeof(int64_t));
    r->target_used = fin_calloc(n_target, 1);
    if (!r->bldm || !r->d_forward || !r->d_backward || !r->distance_to_target || !r->forward_node ||
        !r->forward_cell || !r->fe_used || !r->distance_to_fe || !r->backward_node || !r->target_used) {
        fin_bldm_result_free(r);
        return fin_error(FIN_ERR_MEMORY, "out of memory for BLDM of %zu x %zu nodes", n_fe, n_target);
    }
    return FIN_OK;
}

int fin_bldm_compute(const fin_mesh *fe, const double *fe_x, const char *fe_name, const fin_mesh *target,
                     const double *target_x, const char *target_name, fin_bldm_result *out)
{
    int status = FIN_OK;
    double start = omp_get_wtime(), cpu_start = cpu_seconds();
    fin_bldm_result r;
    memset(&r, 0, sizeof r);
    double *centroids = NULL, *normals = NULL;
    int64_t *adj_start = NULL, *adj = NULL, *fe_tri = NULL, *target_tri = NULL;
    size_t n_fe_tri = 0, n_target_tri = 0;
    fin_point_tree *target_nodes = NULL, *fe_nodes = NULL;
    fin_bvh *target_bvh = NULL, *fe_bvh = NULL;
    memset(out, 0, sizeof *out);

    if (!fe_name)
        fe_name = "FE surface";
    if (!target_name)
        target_name = "target surface";
    FIN_TRY(check_surface(fe, fe_x, fe_name));
    FIN_TRY(check_surface(target, target_x, target_name));
    size_t N = fe->n_points, M = target->n_points, C = target->n_cells;
    FIN_TRY(alloc_result(&r, N, M));

    /* target cells: centroid, normal; node -> cell adjacency (CSR, ascending cell ids) */
    centroids = fin_malloc(3 * C * sizeof *centroids);
    normals = fin_malloc(3 * C * sizeof *normals);
    adj_start = fin_calloc(M + 1, sizeof *adj_start);
    if (!centroids || !normals || !adj_start) {
        status = fin_error(FIN_ERR_MEMORY, "out of memory for %zu target cells", C);
        goto cleanup;
    }
    for (size_t c = 0; c < C; c++) {
        if (cell_geometry(target, target_x, c, centroids + 3 * c, normals + 3 * c) == 0) {
            r.target_cells_skipped++;
            continue;
        }
        const int64_t *ids = fin_mesh_cell_points(target, c);
        for (size_t k = 0; k < fin_mesh_cell_size(target, c); k++)
            adj_start[ids[k] + 1]++;
    }
    for (size_t j = 0; j < M; j++)
        adj_start[j + 1] += adj_start[j];
    adj = fin_malloc((adj_start[M] ? (size_t)adj_start[M] : 1) * sizeof *adj);
    if (!adj) {
        status = fin_error(FIN_ERR_MEMORY, "out of memory for target adjacency");
        goto cleanup;
    }
    {
        int64_t *fill = r.backward_node; /* scratch: fill pointers */
        for (size_t j = 0; j < M; j++)
            fill[j] = adj_start[j];
        for (size_t c = 0; c < C; c++) {
            if (normals[3 * c] == 0 && normals[3 * c + 1] == 0 && normals[3 * c + 2] == 0)
                continue;
            const int64_t *ids = fin_mesh_cell_points(target, c);
            for (size_t k = 0; k < fin_mesh_cell_size(target, c); k++)
                adj[fill[(size_t)ids[k]]++] = (int64_t)c; /* a repeated node repeats the cell: harmless */
        }
        for (size_t j = 0; j < M; j++) {
            r.target_used[j] = fill[j] > adj_start[j];
            r.target_used_count += r.target_used[j];
        }
    }
    for (size_t c = 0; c < fe->n_cells; c++) {
        const int64_t *ids = fin_mesh_cell_points(fe, c);
        for (size_t k = 0; k < fin_mesh_cell_size(fe, c); k++)
            r.fe_used[ids[k]] = 1;
    }
    for (size_t i = 0; i < N; i++)
        r.fe_used_count += r.fe_used[i];
    if (r.target_used_count == 0) {
        status = fin_error(FIN_ERR_INPUT, "%s: every cell has zero area", target_name);
        goto cleanup;
    }

    FIN_TRY(fin_mesh_triangulate(target, &target_tri, &n_target_tri, NULL));
    FIN_TRY(fin_mesh_triangulate(fe, &fe_tri, &n_fe_tri, NULL));
    /* the four trees are independent: build them two by two */
    int built[4] = {FIN_OK, FIN_OK, FIN_OK, FIN_OK};
#pragma omp parallel sections
    {
#pragma omp section
        {
            built[0] = fin_point_tree_create(M, target_x, r.target_used, &target_nodes);
            built[1] = fin_bvh_create(N, fe_x, n_fe_tri, fe_tri, &fe_bvh);
        }
#pragma omp section
        {
            built[2] = fin_point_tree_create(N, fe_x, r.fe_used, &fe_nodes);
            built[3] = fin_bvh_create(M, target_x, n_target_tri, target_tri, &target_bvh);
        }
    }
    for (int k = 0; k < 4; k++)
        FIN_TRY(built[k]);

    /* forward: FE nodes -> target */
    long long n_fe_ll = (long long)N;
#pragma omp parallel for schedule(dynamic, 512)
    for (long long ii = 0; ii < n_fe_ll; ii++) {
        size_t i = (size_t)ii;
        const double *p = fe_x + 3 * i;
        double node2;
        int64_t j = fin_point_tree_nearest(target_nodes, p, &node2);
        int64_t best_cell = -1;
        double best2 = INFINITY;
        for (int64_t k = adj_start[j]; k < adj_start[j + 1]; k++) {
            double d2 = fin_geom_distance2(p, centroids + 3 * adj[k]);
            if (d2 < best2) { /* adjacency is ascending: ties keep the lowest cell */
                best2 = d2;
                best_cell = adj[k];
            }
        }
        const double *c = centroids + 3 * best_cell, *n = normals + 3 * best_cell;
        double v[3] = {p[0] - c[0], p[1] - c[1], p[2] - c[2]};
        r.forward_node[i] = j;
        r.forward_cell[i] = best_cell;
        r.d_forward[i] = fabs(fin_geom_dot(v, n));
        /* node j lies on the target surface, so the surface is no farther than j:
           a bound (with a margin for rounding) that prunes the BVH walk from the start */
        fin_bvh_nearest hit;
        if (!fin_bvh_nearest_point(target_bvh, p, sqrt(node2) * (1 + 1e-9) + 1e-300, &hit))
            fin_bvh_nearest_point(target_bvh, p, INFINITY, &hit);
        r.distance_to_target[i] = sqrt(hit.distance2);
    }
    /* backward: target nodes -> FE */
    long long n_target_ll = (long long)M;
#pragma omp parallel for schedule(dynamic, 512)
    for (long long jj = 0; jj < n_target_ll; jj++) {
        size_t j = (size_t)jj;
        if (!r.target_used[j]) {
            r.backward_node[j] = -1;
            r.distance_to_fe[j] = 0;
            continue;
        }
        const double *q = target_x + 3 * j;
        double node2;
        r.backward_node[j] = fin_point_tree_nearest(fe_nodes, q, &node2);
        fin_bvh_nearest hit;
        if (!fin_bvh_nearest_point(fe_bvh, q, sqrt(node2) * (1 + 1e-9) + 1e-300, &hit))
            fin_bvh_nearest_point(fe_bvh, q, INFINITY, &hit);
        r.distance_to_fe[j] = sqrt(hit.distance2);
    }
    for (size_t j = 0; j < M; j++) {
        int64_t i = r.backward_node[j];
        if (i < 0)
            continue;
        double d = sqrt(fin_geom_distance2(target_x + 3 * j, fe_x + 3 * i));
        if (d > r.d_backward[i])
            r.d_backward[i] = d;
    }
    double h = 0;
    for (size_t i = 0; i < N; i++) {
        r.bldm[i] = r.d_forward[i] > r.d_backward[i] ? r.d_forward[i] : r.d_backward[i];
        if (r.fe_used[i] && r.distance_to_target[i] > h)
            h = r.distance_to_target[i];
    }
    for (size_t j = 0; j < M; j++)
        if (r.target_used[j] && r.distance_to_fe[j] > h)
            h = r.distance_to_fe[j];
    r.hausdorff = h;
    r.wall_s = omp_get_wtime() - start;
    r.cpu_s = cpu_seconds() - cpu_start;
    *out = r;
    memset(&r, 0, sizeof r);
cleanup:
    fin_bldm_result_free(&r);
    fin_free(centroids);
    fin_free(normals);
    fin_free(adj_start);
    fin_free(adj);
    fin_free(fe_tri);
    fin_free(target_tri);
    fin_point_tree_destroy(&target_nodes);
    fin_point_tree_destroy(&fe_nodes);
    fin_bvh_destroy(&target_bvh);
    fin_bvh_destroy(&fe_bvh);
    return status;
}
