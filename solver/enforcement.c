/* enforcement.c: shape enforcement over a shell model (see enforcement.h).
 *
 * Assembly: for every enforced face, the current mid-surface nodes
 * x = X + u go through the face kernel (enforce_gap.c) with the ramped
 * penalty; the nodal forces are external loads, so R -= f and K -= df/dx
 * on the translational equations of the face's nodes.  Faces are processed
 * in an OpenMP loop with atomic adds (the residual and fin_sparse_add_atomic).
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#include "enforcement.h"

#include "log.h"
#include "material.h"
#include "surface_io.h"

#include <math.h>
#include <omp.h>
#include <stdlib.h>
#include <string.h>

static int region_listed(const char *list, const char *name)
{
    size_t n = strlen(name);
    const char *p = list;
    while (p && *p) {
        while (*p == ' ' || *p == ',')
            p++;
        const char *end = p;
        while (*end && *end != ',')
            end++;
        const char *stop = end;
        while (stop > p && stop[-1] == ' ')
            stop--;
        if ((size_t)(stop - p) == n && strncmp(p, name, n) == 0)
            return 1;
        p = end;
    }
    return 0;
}

/* Mark the annulus band: the faces with a node on the annulus (point tag "annulus"),
 * then rows - 1 more rings of faces, each the faces that share a node with the last. */
static int mark_annulus_band(const fin_mesh *mesh, int rows, unsigned char *active)
{
    const fin_array *tag = fin_mesh_point_array(mesh, "annulus");
    if (!tag || tag->type != FIN_ARRAY_INT) {
        fin_warning("[enforce] omit_regions names annulus, but the mesh has no point tag \"annulus\": "
                    "nothing omitted for it");
        return FIN_OK;
    }
    unsigned char *in_band = fin_calloc(mesh->n_points ? mesh->n_points : 1, 1);
    unsigned char *band = fin_calloc(mesh->n_cells ? mesh->n_cells : 1, 1);
    if (!in_band || !band) {
        fin_free(in_band);
        fin_free(band);
        return fin_error(FIN_ERR_MEMORY, "out of memory (annulus band of %zu cells)", mesh->n_cells);
    }
    for (size_t p = 0; p < mesh->n_points; p++)
        in_band[p] = tag->ints[(size_t)tag->components * p] != 0;
    for (int row = 0; row < rows; row++) {
        for (size_t c = 0; c < mesh->n_cells; c++) {
            const int64_t *ids = fin_mesh_cell_points(mesh, c);
            for (size_t k = 0; k < fin_mesh_cell_size(mesh, c); k++)
                if (in_band[ids[k]] == 1)
                    band[c] = 1;
        }
        for (size_t c = 0; c < mesh->n_cells; c++) { /* the band's nodes seed the next row */
            if (!band[c])
                continue;
            const int64_t *ids = fin_mesh_cell_points(mesh, c);
            for (size_t k = 0; k < fin_mesh_cell_size(mesh, c); k++)
                if (!in_band[ids[k]])
                    in_band[ids[k]] = 2;
        }
        for (size_t p = 0; p < mesh->n_points; p++)
            if (in_band[p] == 2)
                in_band[p] = 1;
    }
    for (size_t c = 0; c < mesh->n_cells; c++)
        if (band[c])
            active[c] = 0;
    fin_free(in_band);
    fin_free(band);
    return FIN_OK;
}

/* Mark faces whose tag array (cell array, or all-points-tagged point array) is set,
 * and the annulus band (annulus_rows rows of faces from the annulus). */
static int mark_omitted(const fin_mesh *mesh, const char *omit_regions, int annulus_rows,
                        unsigned char *active)
{
    if (region_listed(omit_regions, "annulus"))
        FIN_CALL(mark_annulus_band(mesh, annulus_rows, active));
    const char *known[] = {"commissure", "coaptation", "belly"};
    for (size_t k = 0; k < sizeof known / sizeof known[0]; k++) {
        if (!region_listed(omit_regions, known[k]))
            continue;
        const fin_array *cells = fin_mesh_cell_array(mesh, known[k]);
        if (cells && cells->type == FIN_ARRAY_INT) {
            for (size_t c = 0; c < mesh->n_cells; c++)
                if (cells->ints[(size_t)cells->components * c] != 0)
                    active[c] = 0;
            continue;
        }
        const fin_set *set = fin_mesh_cell_set(mesh, known[k]);
        if (set) {
            for (size_t i = 0; i < set->count; i++)
                active[set->ids[i]] = 0;
            continue;
        }
        fin_warning("[enforce] omit_regions names %s, but the mesh has no cell tag \"%s\": nothing omitted for it",
                    known[k], known[k]);
    }
    return FIN_OK;
}

/* Leaflet matching: sort the target triangles by the "leaflet" label of their cell
 * (stable, so each group keeps the target's order), one BVH per label, and each FE
 * face pointed at the group of its own cell's label.  A leaflet pulled onto the other
 * leaflet's sheet (the nearest hit where two coapting sheets lie a thickness apart)
 * then cannot happen. */
static int group_by_leaflet(fin_enforcement *e, const fin_array *target_leaflet, const int64_t *parent,
                            const fin_array *mesh_leaflet)
{
    int status = FIN_OK;
    size_t n = e->n_triangles;
    int *label = fin_malloc((n + 1) * sizeof *label);
    int64_t *sorted = fin_malloc((3 * n + 1) * sizeof *sorted);
    if (!label || !sorted) {
        status = fin_error(FIN_ERR_MEMORY, "out of memory (leaflet groups of %zu triangles)", n);
        goto cleanup;
    }
    for (size_t t = 0; t < n; t++)
        label[t] = target_leaflet->ints[parent[t]];
    /* the distinct labels, ascending (a valve has two or three leaflets) */
    e->group_label = fin_malloc((n + 1) * sizeof *e->group_label);
    e->group_start = fin_calloc(n + 2, sizeof *e->group_start);
    if (!e->group_label || !e->group_start) {
        status = fin_error(FIN_ERR_MEMORY, "out of memory (leaflet groups)");
        goto cleanup;
    }
    for (size_t t = 0; t < n; t++) {
        size_t g = 0;
        while (g < e->n_groups && e->group_label[g] < label[t])
            g++;
        if (g < e->n_groups && e->group_label[g] == label[t])
            continue;
        memmove(e->group_label + g + 1, e->group_label + g, (e->n_groups - g) * sizeof *e->group_label);
        e->group_label[g] = label[t];
        e->n_groups++;
    }
    size_t filled = 0;
    for (size_t g = 0; g < e->n_groups; g++) {
        e->group_start[g] = filled;
        for (size_t t = 0; t < n; t++)
            if (label[t] == e->group_label[g]) {
                memcpy(sorted + 3 * filled, e->triangles + 3 * t, 3 * sizeof *sorted);
                filled++;
            }
    }
    e->group_start[e->n_groups] = filled;
    memcpy(e->triangles, sorted, 3 * n * sizeof *sorted);
    e->group_bvh = fin_calloc(e->n_groups + 1, sizeof *e->group_bvh);
    e->face_group = fin_malloc((e->n_faces + 1) * sizeof *e->face_group);
    if (!e->group_bvh || !e->face_group) {
        status = fin_error(FIN_ERR_MEMORY, "out of memory (leaflet groups)");
        goto cleanup;
    }
    for (size_t g = 0; g < e->n_groups; g++)
        FIN_TRY(fin_bvh_create(e->target->n_points, e->target->points, e->group_start[g + 1] - e->group_start[g],
                               e->triangles + 3 * e->group_start[g], &e->group_bvh[g]));
    for (size_t face = 0; face < e->n_faces; face++) {
        e->face_group[face] = -1;
        for (size_t g = 0; g < e->n_groups; g++)
            if (e->group_label[g] == mesh_leaflet->ints[face])
                e->face_group[face] = (int)g;
    }
cleanup:
    fin_free(label);
    fin_free(sorted);
    return status;
}

/* The target query of one face: the whole target, or its leaflet's group (NULL when
 * the target has no triangle of that leaflet). */
static int face_query(const fin_enforcement *e, size_t face, fin_enforce_target *query)
{
    *query = e->query;
    if (e->n_groups == 0)
        return 1;
    int g = e->face_group[face];
    if (g < 0)
        return 0;
    query->bvh = e->group_bvh[g];
    query->triangles = e->triangles + 3 * e->group_start[g];
    return 1;
}

int fin_enforcement_create(const fin_mesh *mesh, const fin_model *model, const char *target_path,
                           const char *omit_regions, const fin_enforcement_settings *settings,
                           fin_enforcement **out)
{
    int status = FIN_OK;
    fin_enforcement *e = NULL;
    int64_t *parent = NULL;
    *out = NULL;
    if (!(settings->penalty >= 0.0) || !(settings->penalty_scale > 0.0) ||
        !(settings->search_radius > 0.0) || !(settings->gap_saturation >= 0.0) || settings->annulus_rows < 1)
        return fin_error(FIN_ERR_USAGE,
                         "[enforce] penalty must be >= 0, penalty_scale > 0, search_radius > 0, "
                         "gap_saturation >= 0 and annulus_rows >= 1 (got %g MPa/mm, %g, %g mm, %g mm, %d)",
                         settings->penalty, settings->penalty_scale, settings->search_radius,
                         settings->gap_saturation, settings->annulus_rows);
    if (mesh->n_cells != model->n_elements)
        return fin_error(FIN_ERR_INTERNAL, "enforcement: mesh has %zu cells, model %zu elements",
                         mesh->n_cells, model->n_elements);
    e = fin_calloc(1, sizeof *e);
    if (!e)
        return fin_error(FIN_ERR_MEMORY, "out of memory (enforcement)");
    FIN_TRY(fin_mesh_read(target_path, &e->target));
    if (e->target->n_cells == 0) {
        status = fin_error(FIN_ERR_INPUT, "%s: the target surface has no triangles or quads", target_path);
        goto cleanup;
    }
    e->n_faces = model->n_elements;
    FIN_TRY(fin_mesh_triangulate(e->target, &e->triangles, &e->n_triangles, &parent));
    const fin_array *target_leaflet = fin_mesh_cell_array(e->target, "leaflet");
    const fin_array *mesh_leaflet = fin_mesh_cell_array(mesh, "leaflet");
    int labelled = target_leaflet && target_leaflet->type == FIN_ARRAY_INT && target_leaflet->components == 1 &&
                   mesh_leaflet && mesh_leaflet->type == FIN_ARRAY_INT && mesh_leaflet->components == 1;
    if (settings->match_leaflets == 1 && !labelled) {
        status = fin_error(FIN_ERR_INPUT,
                           "[enforce] match_leaflets = yes, but %s: an int cell array \"leaflet\" is "
                           "missing (the target %s, the mesh %s)",
                           target_path, target_leaflet ? "has one" : "has none", mesh_leaflet ? "has one" : "has none");
        goto cleanup;
    }
    if (settings->match_leaflets != 0 && labelled)
        FIN_TRY(group_by_leaflet(e, target_leaflet, parent, mesh_leaflet));
    else
        FIN_TRY(fin_bvh_create(e->target->n_points, e->target->points, e->n_triangles, e->triangles,
                               &e->bvh));
    e->query.bvh = e->bvh;
    e->query.points = e->target->points;
    e->query.triangles = e->triangles;
    e->query.search_radius = settings->search_radius;
    e->query.gap_saturation = settings->gap_saturation;
    e->ramp_target = settings->ramp && settings->ramp_target;
    e->query.repulsive_only = !settings->tension;
    e->active = fin_malloc(e->n_faces);
    e->points = fin_calloc(4 * e->n_faces, sizeof *e->points);
    if (!e->active || !e->points) {
        status = fin_error(FIN_ERR_MEMORY, "out of memory (enforcement state of %zu faces)", e->n_faces);
        goto cleanup;
    }
    memset(e->active, 1, e->n_faces);
    for (size_t q = 0; q < 4 * e->n_faces; q++)
        e->points[q].triangle = -1; /* no hit yet */
    FIN_TRY(mark_omitted(mesh, omit_regions ? omit_regions : "", settings->annulus_rows, e->active));
    /* automatic penalty E/h from the first section */
    double youngs = 0.0, poisson = 0.0;
    fin_material_small_strain(&model->sections[0].material, &youngs, &poisson);
    double thickness = model->sections[0].shell.thickness;
    e->penalty_auto = youngs / thickness;
    e->penalty = settings->penalty > 0.0 ? settings->penalty : settings->penalty_scale * e->penalty_auto;
    e->ramp = settings->ramp;
    if (!(e->penalty > 0.0) || !isfinite(e->penalty)) {
        status = fin_error(FIN_ERR_INPUT, "[enforce] the penalty is %g MPa/mm: it must be positive and finite",
                           e->penalty);
        goto cleanup;
    }
    *out = e;
    e = NULL;
cleanup:
    fin_enforcement_destroy(&e);
    fin_free(parent);
    return status;
}

void fin_enforcement_destroy(fin_enforcement **enforcement)
{
    if (!enforcement || !*enforcement)
        return;
    fin_enforcement *e = *enforcement;
    fin_bvh_destroy(&e->bvh);
    for (size_t g = 0; g < e->n_groups; g++)
        fin_bvh_destroy(&e->group_bvh[g]);
    fin_free(e->group_bvh);
    fin_free(e->group_label);
    fin_free(e->group_start);
    fin_free(e->face_group);
    fin_free(e->triangles);
    fin_mesh_destroy(&e->target);
    fin_free(e->active);
    fin_free(e->points);
    fin_free(e);
    *enforcement = NULL;
}

/* Current positions (and equations, when @p eq is not NULL) of a face's nodes. */
static void face_nodes(const fin_model *model, const double *state, size_t face, double x[12], int64_t eq[12])
{
    const int64_t *nodes = model->conn + 4 * face;
    for (int a = 0; a < 4; a++)
        for (int k = 0; k < 3; k++) {
            size_t node = (size_t)nodes[a];
            x[3 * a + k] = model->X[3 * node + k] + state[6 * node + (size_t)k];
            if (eq)
                eq[3 * a + k] = model->eq[6 * node + (size_t)k];
        }
}

int fin_enforcement_assemble(void *enforcement, const fin_model *model, const double *state,
                             double time, double *R, int tangent)
{
    fin_enforcement *e = enforcement;
    double start = omp_get_wtime();
    double ramp = e->ramp ? fmin(fmax(time, 0.0), 1.0) : 1.0;
    long hits = 0, misses = 0, switches = 0;
    int failed = 0;
    if (e->ramp_target && !e->gaps_recorded) {
        /* the first assembly is at the starting state: its gaps are g_0 */
        e->query.start_share = 0.0;
        for (size_t face = 0; face < e->n_faces; face++) {
            if (!e->active[face])
                continue;
            double x[12], f[12];
            face_nodes(model, state, face, x, NULL);
            fin_enforce_point *points = e->points + 4 * face;
            fin_enforce_target query;
            if (face_query(e, face, &query))
                fin_enforce_face(&query, x, 0.0, points, f, NULL);
            for (int q = 0; q < 4; q++)
                points[q].gap_start = points[q].triangle >= 0 ? points[q].gap : 0.0;
        }
        e->gaps_recorded = 1;
    }
    /* the penalty ramp scales eps; the target ramp keeps eps and takes (1 - ramp) of
     * each point's starting gap off its gap */
    double penalty = e->ramp_target ? e->penalty : ramp * e->penalty;
    e->query.start_share = e->ramp_target ? 1.0 - ramp : 0.0;
    e->ramp_factor = ramp;
#pragma omp parallel for schedule(dynamic, 64) reduction(+ : hits, misses, switches)
    for (size_t face = 0; face < e->n_faces; face++) {
        if (!e->active[face])
            continue;
        double x[12], f[12], K[144];
        int64_t eq[12];
        face_nodes(model, state, face, x, eq);
        fin_enforce_point *points = e->points + 4 * face;
        int64_t before[4];
        for (int q = 0; q < 4; q++)
            before[q] = points[q].triangle;
        fin_enforce_target query;
        int found = face_query(e, face, &query) ? fin_enforce_face(&query, x, penalty, points, f, tangent ? K : NULL) : 0;
        for (int q = 0; q < 4; q++)
            switches += points[q].triangle != before[q]; /* another triangle, or hit <-> miss */
        hits += found;
        misses += 4 - found;
        if (found == 0)
            continue;
        if (R)
            for (int i = 0; i < 12; i++)
                if (eq[i] >= 0) {
#pragma omp atomic
                    R[eq[i]] -= f[i];
                }
        if (tangent) {
            for (int i = 0; i < 144; i++)
                K[i] = -K[i];
            if (fin_sparse_add_atomic(model->K, 12, eq, K) != FIN_OK) {
#pragma omp atomic write
                failed = 1;
            }
        }
    }
    e->hits = hits;
    e->misses = misses;
    e->switches = switches;
    e->seconds_search += omp_get_wtime() - start;
    if (failed)
        return fin_error(FIN_ERR_INTERNAL, "enforcement: a face's equations are not in the tangent pattern");
    return FIN_OK;
}

void fin_enforcement_augment(fin_enforcement *e, double *change)
{
    double old_norm2 = 0.0, new_norm2 = 0.0, diff2 = 0.0;
    for (size_t face = 0; face < e->n_faces; face++) {
        if (!e->active[face])
            continue;
        for (int q = 0; q < 4; q++) {
            fin_enforce_point *p = &e->points[4 * face + (size_t)q];
            double w = p->weight_area;
            double updated =
                p->triangle >= 0 ? p->lambda + e->penalty * fin_enforce_traction_gap(&e->query, p, p->gap, NULL) : 0.0;
            if (e->query.repulsive_only && updated > 0.0)
                updated = 0.0;
            old_norm2 += w * p->lambda * p->lambda;
            new_norm2 += w * updated * updated;
            diff2 += w * (updated - p->lambda) * (updated - p->lambda);
            p->lambda = updated;
        }
    }
    (void)old_norm2;
    *change = new_norm2 > 0.0 ? sqrt(diff2 / new_norm2) : 0.0;
}

int fin_enforcement_node_fields(const fin_enforcement *e, const fin_model *model, double *gap,
                                double *traction, int *omitted)
{
    size_t n = model->n_nodes;
    double *weight = fin_calloc(n, sizeof *weight);
    int *faces = fin_calloc(n, sizeof *faces), *omitted_faces = fin_calloc(n, sizeof *omitted_faces);
    if (!weight || !faces || !omitted_faces) {
        fin_free(weight);
        fin_free(faces);
        fin_free(omitted_faces);
        return fin_error(FIN_ERR_MEMORY, "out of memory (enforcement fields)");
    }
    for (size_t i = 0; i < n; i++) {
        gap[i] = 0.0;
        traction[i] = 0.0;
    }
    /* Gauss point q of the quad is nearest to node q (both ordered around the face). */
    for (size_t face = 0; face < e->n_faces; face++) {
        const int64_t *nodes = model->conn + 4 * face;
        for (int q = 0; q < 4; q++) {
            size_t node = (size_t)nodes[q];
            if (q == 3 && nodes[3] == nodes[2])
                continue; /* degenerate quad: the triangle's third node once */
            faces[node]++;
            if (!e->active[face]) {
                omitted_faces[node]++;
                continue;
            }
            const fin_enforce_point *p = &e->points[4 * face + (size_t)q];
            if (p->triangle < 0)
                continue;
            double t = p->lambda + (e->ramp_target ? 1.0 : e->ramp_factor) * e->penalty *
                                       fin_enforce_traction_gap(&e->query, p, p->gap, NULL);
            if (e->query.repulsive_only && t > 0.0)
                t = 0.0;
            gap[node] += p->weight_area * p->gap;
            traction[node] += p->weight_area * t;
            weight[node] += p->weight_area;
        }
    }
    for (size_t i = 0; i < n; i++) {
        if (weight[i] > 0.0) {
            gap[i] /= weight[i];
            traction[i] /= weight[i];
        }
        if (omitted)
            omitted[i] = faces[i] > 0 && omitted_faces[i] == faces[i];
    }
    fin_free(weight);
    fin_free(faces);
    fin_free(omitted_faces);
    return FIN_OK;
}

double fin_enforcement_gap_rms(const fin_enforcement *e)
{
    double sum = 0.0, area = 0.0;
    for (size_t face = 0; face < e->n_faces; face++) {
        if (!e->active[face])
            continue;
        for (int q = 0; q < 4; q++) {
            const fin_enforce_point *p = &e->points[4 * face + (size_t)q];
            if (p->triangle < 0)
                continue;
            sum += p->weight_area * p->gap * p->gap;
            area += p->weight_area;
        }
    }
    return area > 0.0 ? sqrt(sum / area) : 0.0;
}

static int compare_doubles(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

void fin_enforcement_gap_stats(const fin_enforcement *e, double *median_abs, double *max_abs)
{
    size_t count = 0;
    double *values = fin_malloc(4 * e->n_faces * sizeof *values);
    *median_abs = 0.0;
    *max_abs = 0.0;
    if (!values)
        return;
    for (size_t face = 0; face < e->n_faces; face++) {
        if (!e->active[face])
            continue;
        for (int q = 0; q < 4; q++) {
            const fin_enforce_point *p = &e->points[4 * face + (size_t)q];
            if (p->triangle >= 0)
                values[count++] = fabs(p->gap);
        }
    }
    if (count) {
        qsort(values, count, sizeof *values, compare_doubles);
        *median_abs = count % 2 ? values[count / 2] : 0.5 * (values[count / 2 - 1] + values[count / 2]);
        *max_abs = values[count - 1];
    }
    fin_free(values);
}

long fin_enforcement_switches(void *enforcement)
{
    return ((const fin_enforcement *)enforcement)->switches;
}

void fin_enforcement_freeze(void *enforcement, int on)
{
    ((fin_enforcement *)enforcement)->query.frozen = on != 0;
}
