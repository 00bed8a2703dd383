/* loads.c: constraints and the chordae-emulating force from region tags.
 *
 * CEF (paper Section 2.1.1, after Rego et al. 2018): F_a = F_total (l_a / L) n,
 * where l_a is half the length of the free-edge segments at node a (segments:
 * boundary edges of the mesh, used by one cell only, with both end nodes tagged
 * "free_edge"), L their total length, and n the unit normal of the annulus
 * best-fit plane (fin_geom_best_fit_plane: smallest-eigenvalue eigenvector of
 * the scatter matrix) oriented so that n . sum(cell normals) < 0, i.e. toward
 * the ventricle.  A node tagged free_edge without a free-edge segment gets
 * no force.
 * Chordae (fin_loads_chordae): the finesse-chordae JSON of finesse-synth
 * (docs/readme/meshing.md); each chord joins the free_edge node nearest to
 * its insertion point to its papillary tip (a fixed point), rest length the
 * reference distance between that node and the tip, force-stretch law of
 * [chordae] (spring.h).  [chordae] insertion_branches > 1 spreads a chord
 * over a fan of that many nearest free-edge nodes (each 1/n of the force):
 * a chord on one node of a 1 mm mesh pulls with ~25 times the node's share
 * of the pressure, and on TC3 inverted the elements above its insertion.
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#include "loads.h"

#include "geom.h"
#include "log.h"

#include <jansson.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

int fin_loads_tagged_nodes(const fin_mesh *mesh, const char *name, int **flags, size_t *count)
{
    int *f = fin_calloc(mesh->n_points ? mesh->n_points : 1, sizeof *f);
    if (!f)
        return fin_error(FIN_ERR_MEMORY, "out of memory (tags)");
    const fin_array *a = fin_mesh_point_array(mesh, name);
    if (a && a->type == FIN_ARRAY_INT)
        for (size_t i = 0; i < mesh->n_points; i++)
            f[i] = a->ints[(size_t)a->components * i] != 0;
    else if (a && a->type == FIN_ARRAY_REAL)
        for (size_t i = 0; i < mesh->n_points; i++)
            f[i] = a->reals[(size_t)a->components * i] != 0.0;
    const fin_set *set = fin_mesh_node_set(mesh, name);
    if (set)
        for (size_t i = 0; i < set->count; i++)
            if (set->ids[i] >= 0 && (size_t)set->ids[i] < mesh->n_points)
                f[set->ids[i]] = 1;
    size_t c = 0;
    for (size_t i = 0; i < mesh->n_points; i++)
        c += (size_t)f[i];
    *flags = f;
    if (count)
        *count = c;
    return FIN_OK;
}

int fin_loads_constrain_tagged(fin_model *model, const fin_mesh *mesh, const char *name,
                               const double *displacement, size_t *count)
{
    int *flags = NULL;
    size_t c = 0;
    FIN_CALL(fin_loads_tagged_nodes(mesh, name, &flags, &c));
    for (size_t a = 0; a < mesh->n_points; a++)
        if (flags[a])
            for (int k = 0; k < 3; k++)
                fin_model_fix(model, a, k, displacement ? displacement[3 * a + k] : 0.0);
    fin_free(flags);
    if (count)
        *count = c;
    return FIN_OK;
}

static int compare_edge(const void *pa, const void *pb)
{
    const int64_t *a = pa, *b = pb;
    if (a[0] != b[0])
        return a[0] < b[0] ? -1 : 1;
    return (a[1] > b[1]) - (a[1] < b[1]);
}

int fin_loads_cef(fin_model *model, const fin_mesh *mesh, double total_force, double direction[3],
                  double *length)
{
    int status = FIN_OK;
    int *fe = NULL, *an = NULL;
    int64_t *edges = NULL;
    double *share = NULL, *ring = NULL;
    size_t n_fe = 0, n_an = 0, n_edges = 0;
    FIN_TRY(fin_loads_tagged_nodes(mesh, "free_edge", &fe, &n_fe));
    FIN_TRY(fin_loads_tagged_nodes(mesh, "annulus", &an, &n_an));
    if (n_fe == 0) {
        status = fin_error(FIN_ERR_INPUT, "CEF: the mesh has no nodes tagged free_edge");
        goto cleanup;
    }
    if (n_an < 3) {
        status = fin_error(FIN_ERR_INPUT, "CEF: the mesh has %zu nodes tagged annulus (3 or more needed for its plane)", n_an);
        goto cleanup;
    }
    edges = fin_malloc(2 * (size_t)mesh->offsets[mesh->n_cells] * sizeof *edges + 1);
    share = fin_calloc(mesh->n_points, sizeof *share);
    ring = fin_malloc(3 * n_an * sizeof *ring);
    if (!edges || !share || !ring) {
        status = fin_error(FIN_ERR_MEMORY, "CEF: out of memory");
        goto cleanup;
    }
    double sum_normal[3] = {0, 0, 0};
    for (size_t e = 0; e < mesh->n_cells; e++) {
        size_t m = fin_mesh_cell_size(mesh, e);
        const int64_t *c = fin_mesh_cell_points(mesh, e);
        for (size_t k = 0; k < m; k++) {
            int64_t a = c[k], b = c[(k + 1) % m];
            edges[2 * n_edges] = a < b ? a : b;
            edges[2 * n_edges + 1] = a < b ? b : a;
            n_edges++;
        }
        double nrm[3];
        if (m == 4)
            fin_geom_quad_area_vector(mesh->points + 3 * c[0], mesh->points + 3 * c[1],
                                      mesh->points + 3 * c[2], mesh->points + 3 * c[3], nrm);
        else
            fin_geom_triangle_area_vector(mesh->points + 3 * c[0], mesh->points + 3 * c[1],
                                          mesh->points + 3 * c[2], nrm);
        for (int k = 0; k < 3; k++)
            sum_normal[k] += nrm[k];
    }
    qsort(edges, n_edges, 2 * sizeof *edges, compare_edge);
    double total_length = 0.0;
    for (size_t i = 0; i < n_edges;) {
        size_t j = i + 1;
        while (j < n_edges && compare_edge(edges + 2 * i, edges + 2 * j) == 0)
            j++;
        int64_t a = edges[2 * i], b = edges[2 * i + 1];
        if (j == i + 1 && fe[a] && fe[b]) {
            double l = sqrt(fin_geom_distance2(mesh->points + 3 * a, mesh->points + 3 * b));
            share[a] += 0.5 * l;
            share[b] += 0.5 * l;
            total_length += l;
        }
        i = j;
    }
    if (!(total_length > 0.0)) {
        status = fin_error(FIN_ERR_INPUT, "CEF: no free-edge segment (boundary edge with both nodes tagged free_edge)");
        goto cleanup;
    }
    size_t p = 0;
    for (size_t a = 0; a < mesh->n_points; a++)
        if (an[a]) {
            memcpy(ring + 3 * p, mesh->points + 3 * a, 3 * sizeof *ring);
            p++;
        }
    double centroid[3], n[3];
    FIN_TRY(fin_geom_best_fit_plane(n_an, ring, centroid, n));
    if (fin_geom_dot(n, sum_normal) > 0.0)
        for (int k = 0; k < 3; k++)
            n[k] = -n[k];
    if (!model->force) {
        model->force = fin_calloc(6 * model->n_nodes, sizeof *model->force);
        if (!model->force) {
            status = fin_error(FIN_ERR_MEMORY, "CEF: out of memory");
            goto cleanup;
        }
    }
    for (size_t a = 0; a < mesh->n_points; a++)
        for (int k = 0; k < 3; k++)
            model->force[6 * a + (size_t)k] += total_force * share[a] / total_length * n[k];
    if (direction)
        memcpy(direction, n, sizeof n);
    if (length)
        *length = total_length;
cleanup:
    fin_free(fe);
    fin_free(an);
    fin_free(edges);
    fin_free(share);
    fin_free(ring);
    return status;
}

int fin_loads_free_edge_segments(const fin_mesh *mesh, int64_t **segments, size_t *count)
{
    int status = FIN_OK;
    int *fe = NULL;
    int64_t *edges = NULL, *out = NULL;
    size_t n_fe = 0, n_edges = 0, n_out = 0;
    *segments = NULL;
    *count = 0;
    FIN_TRY(fin_loads_tagged_nodes(mesh, "free_edge", &fe, &n_fe));
    edges = fin_malloc(2 * (size_t)mesh->offsets[mesh->n_cells] * sizeof *edges + 1);
    out = fin_malloc(2 * (size_t)mesh->offsets[mesh->n_cells] * sizeof *out + 1);
    if (!edges || !out) {
        status = fin_error(FIN_ERR_MEMORY, "free edge: out of memory");
        goto cleanup;
    }
    for (size_t e = 0; e < mesh->n_cells; e++) {
        size_t m = fin_mesh_cell_size(mesh, e);
        const int64_t *c = fin_mesh_cell_points(mesh, e);
        for (size_t k = 0; k < m; k++) {
            int64_t a = c[k], b = c[(k + 1) % m];
            if (a == b)
                continue;
            edges[2 * n_edges] = a < b ? a : b;
            edges[2 * n_edges + 1] = a < b ? b : a;
            n_edges++;
        }
    }
    qsort(edges, n_edges, 2 * sizeof *edges, compare_edge);
    for (size_t i = 0; i < n_edges;) {
        size_t j = i + 1;
        while (j < n_edges && compare_edge(edges + 2 * i, edges + 2 * j) == 0)
            j++;
        int64_t a = edges[2 * i], b = edges[2 * i + 1];
        if (j == i + 1 && fe[a] && fe[b]) {
            out[2 * n_out] = a;
            out[2 * n_out + 1] = b;
            n_out++;
        }
        i = j;
    }
    *segments = out;
    *count = n_out;
    out = NULL;
cleanup:
    fin_free(fe);
    fin_free(edges);
    fin_free(out);
    return status;
}

int fin_loads_chordae(fin_model *model, const fin_mesh *mesh, const char *path,
                      const fin_spring_law *law, int branches, size_t *count)
{
    int status = FIN_OK;
    int *fe = NULL;
    size_t n_fe = 0, added = 0;
    json_error_t jerr;
    json_t *root = json_load_file(path, 0, &jerr);
    if (count)
        *count = 0;
    if (!root)
        return fin_error(FIN_ERR_INPUT, "%s:%d: chordae file: %s", path, jerr.line, jerr.text);
    json_t *tips = json_object_get(root, "papillary_tips");
    json_t *list = json_object_get(root, "chordae");
    const char *format = json_string_value(json_object_get(root, "format"));
    if (!format || strcmp(format, "finesse-chordae") != 0 || !json_is_array(tips) ||
        !json_is_array(list)) {
        status = fin_error(FIN_ERR_FORMAT,
                           "%s: not a finesse-chordae file (keys format, papillary_tips, chordae)", path);
        goto cleanup;
    }
    char why[256] = "";
    if (fin_spring_law_check(law, why, sizeof why) != 0) {
        status = fin_error(FIN_ERR_INPUT, "[chordae]: %s", why);
        goto cleanup;
    }
    FIN_TRY(fin_loads_tagged_nodes(mesh, "free_edge", &fe, &n_fe));
    if (n_fe == 0 && json_array_size(list) > 0) {
        status = fin_error(FIN_ERR_INPUT, "chordae (%s): the mesh has no node tagged free_edge", path);
        goto cleanup;
    }
    for (size_t c = 0; c < json_array_size(list); c++) {
        json_t *chord = json_array_get(list, c);
        json_t *ins = json_object_get(chord, "insertion");
        json_t *tip_index = json_object_get(chord, "tip");
        double p[3], tip[3];
        if (!json_is_array(ins) || json_array_size(ins) != 3 || !json_is_integer(tip_index) ||
            json_integer_value(tip_index) < 0 ||
            (size_t)json_integer_value(tip_index) >= json_array_size(tips)) {
            status = fin_error(FIN_ERR_FORMAT, "%s: chord %zu: expected \"insertion\" [x, y, z] and "
                               "a \"tip\" index below %zu", path, c, json_array_size(tips));
            goto cleanup;
        }
        json_t *pos = json_object_get(json_array_get(tips, (size_t)json_integer_value(tip_index)),
                                      "position");
        if (!json_is_array(pos) || json_array_size(pos) != 3) {
            status = fin_error(FIN_ERR_FORMAT, "%s: papillary tip %lld: expected \"position\" [x, y, z]",
                               path, (long long)json_integer_value(tip_index));
            goto cleanup;
        }
        for (int k = 0; k < 3; k++) {
            p[k] = json_number_value(json_array_get(ins, (size_t)k));
            tip[k] = json_number_value(json_array_get(pos, (size_t)k));
        }
        /* the fan's nodes: the n free-edge nodes nearest the insertion, nearest first */
        enum { MAX_BRANCHES = 16 };
        int n_branch = branches < 1 ? 1 : (branches > MAX_BRANCHES ? MAX_BRANCHES : branches);
        int64_t node[MAX_BRANCHES];
        double node_d2[MAX_BRANCHES];
        int found = 0;
        for (size_t a = 0; a < mesh->n_points; a++) {
            if (!fe[a])
                continue;
            double d = fin_geom_distance2(mesh->points + 3 * a, p);
            if (found == n_branch && d >= node_d2[found - 1])
                continue;
            int k = found < n_branch ? found++ : found - 1;
            for (; k > 0 && node_d2[k - 1] > d; k--) {
                node[k] = node[k - 1];
                node_d2[k] = node_d2[k - 1];
            }
            node[k] = (int64_t)a;
            node_d2[k] = d;
        }
        if (found < n_branch) {
            status = fin_error(FIN_ERR_INPUT, "%s: chord %zu: [chordae] insertion_branches %d but the mesh "
                               "has %d free_edge nodes", path, c, n_branch, found);
            goto cleanup;
        }
        /* the file's rest length when it gives one, else straight in the mesh's geometry */
        json_t *rest = json_object_get(chord, "rest_length");
        if (rest && !json_is_number(rest)) {
            status = fin_error(FIN_ERR_FORMAT, "%s: chord %zu: \"rest_length\" must be a number (mm)", path, c);
            goto cleanup;
        }
        double near_tip = sqrt(fin_geom_distance2(mesh->points + 3 * node[0], tip));
        double chord_rest = rest ? json_number_value(rest) : near_tip;
        for (int k = 0; k < n_branch; k++) {
            fin_model_spring sp;
            memset(&sp, 0, sizeof sp);
            sp.node = node[k];
            sp.node_b = -1;
            memcpy(sp.anchor, tip, sizeof tip);
            sp.rest_length = chord_rest + sqrt(fin_geom_distance2(mesh->points + 3 * node[k], tip)) - near_tip;
            sp.law = *law;
            sp.law.force_taut = law->force_taut / n_branch;
            if (!(sp.rest_length > 0.0)) {
                status = fin_error(FIN_ERR_INPUT, "%s: chord %zu: rest length %g mm (node %lld): must be > 0",
                                   path, c, sp.rest_length, (long long)node[k]);
                goto cleanup;
            }
            FIN_TRY(fin_model_add_spring(model, &sp));
        }
        added++;
    }
    if (count)
        *count = added;
cleanup:
    fin_free(fe);
    json_decref(root);
    return status;
}
