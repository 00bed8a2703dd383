/* mesh.c: the mesh container (see mesh.h).
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#include "mesh.h"

#include "geom.h"
#include "log.h"

#include <math.h>
#include <string.h>

void fin_array_destroy(fin_array **array)
{
    if (!array || !*array)
        return;
    fin_free((*array)->name);
    fin_free((*array)->ints);
    fin_free((*array)->reals);
    fin_free(*array);
    *array = NULL;
}

static void array_list_clear(fin_array_list *list)
{
    for (size_t i = 0; i < list->count; i++)
        fin_array_destroy(&list->items[i]);
    fin_free(list->items);
    list->items = NULL;
    list->count = 0;
}

static void set_destroy(fin_set **set)
{
    if (!set || !*set)
        return;
    fin_free((*set)->name);
    fin_free((*set)->ids);
    fin_free(*set);
    *set = NULL;
}

static void set_list_clear(fin_set_list *list)
{
    for (size_t i = 0; i < list->count; i++)
        set_destroy(&list->items[i]);
    fin_free(list->items);
    list->items = NULL;
    list->count = 0;
}

int fin_mesh_create(fin_mesh **out)
{
    *out = NULL;
    fin_mesh *mesh = fin_calloc(1, sizeof *mesh);
    if (!mesh)
        return fin_error(FIN_ERR_MEMORY, "out of memory creating a mesh");
    mesh->offsets = fin_calloc(1, sizeof *mesh->offsets);
    mesh->metadata = json_object();
    if (!mesh->offsets || !mesh->metadata) {
        fin_mesh_destroy(&mesh);
        return fin_error(FIN_ERR_MEMORY, "out of memory creating a mesh");
    }
    *out = mesh;
    return FIN_OK;
}

void fin_mesh_destroy(fin_mesh **mesh)
{
    if (!mesh || !*mesh)
        return;
    fin_mesh *m = *mesh;
    fin_free(m->points);
    fin_free(m->offsets);
    fin_free(m->connectivity);
    fin_free(m->cell_types);
    array_list_clear(&m->point_data);
    array_list_clear(&m->cell_data);
    set_list_clear(&m->node_sets);
    set_list_clear(&m->cell_sets);
    json_decref(m->metadata);
    fin_free(m);
    *mesh = NULL;
}

int fin_mesh_set_points(fin_mesh *mesh, size_t n, const double *xyz)
{
    double *copy = fin_malloc(3 * n * sizeof *copy);
    if (!copy)
        return fin_error(FIN_ERR_MEMORY, "out of memory for %zu points", n);
    if (n)
        memcpy(copy, xyz, 3 * n * sizeof *copy);
    fin_free(mesh->points);
    mesh->points = copy;
    mesh->n_points = n;
    return FIN_OK;
}

int fin_mesh_add_cell(fin_mesh *mesh, enum fin_cell_type type, size_t n, const int64_t *ids)
{
    if (mesh->n_cells + 1 > mesh->cell_capacity) {
        size_t capacity = mesh->cell_capacity ? 2 * mesh->cell_capacity : 64;
        int64_t *offsets = fin_realloc_array(mesh->offsets, capacity + 1, sizeof *offsets);
        if (!offsets)
            return fin_error(FIN_ERR_MEMORY, "out of memory for %zu cells", capacity);
        mesh->offsets = offsets;
        unsigned char *types = fin_realloc_array(mesh->cell_types, capacity, 1);
        if (!types)
            return fin_error(FIN_ERR_MEMORY, "out of memory for %zu cells", capacity);
        mesh->cell_types = types;
        mesh->cell_capacity = capacity;
    }
    size_t used = (size_t)mesh->offsets[mesh->n_cells];
    if (used + n > mesh->connectivity_capacity) {
        size_t capacity = mesh->connectivity_capacity ? 2 * mesh->connectivity_capacity : 256;
        while (capacity < used + n)
            capacity *= 2;
        int64_t *connectivity = fin_realloc_array(mesh->connectivity, capacity, sizeof *connectivity);
        if (!connectivity)
            return fin_error(FIN_ERR_MEMORY, "out of memory for cell connectivity");
        mesh->connectivity = connectivity;
        mesh->connectivity_capacity = capacity;
    }
    memcpy(mesh->connectivity + used, ids, n * sizeof *ids);
    mesh->cell_types[mesh->n_cells] = (unsigned char)type;
    mesh->n_cells++;
    mesh->offsets[mesh->n_cells] = (int64_t)(used + n);
    return FIN_OK;
}

static fin_array *array_list_find(const fin_array_list *list, const char *name)
{
    for (size_t i = 0; i < list->count; i++)
        if (strcmp(list->items[i]->name, name) == 0)
            return list->items[i];
    return NULL;
}

static void array_list_remove(fin_array_list *list, const char *name)
{
    for (size_t i = 0; i < list->count; i++) {
        if (strcmp(list->items[i]->name, name) == 0) {
            fin_array_destroy(&list->items[i]);
            memmove(list->items + i, list->items + i + 1, (list->count - i - 1) * sizeof *list->items);
            list->count--;
            return;
        }
    }
}

static int array_list_add(fin_array_list *list, const char *name, enum fin_array_type type,
                          int components, size_t tuples, fin_array **out)
{
    if (out)
        *out = NULL;
    if (components < 1)
        return fin_error(FIN_ERR_INTERNAL, "array %s: %d components", name, components);
    fin_array *array = fin_calloc(1, sizeof *array);
    if (!array)
        return fin_error(FIN_ERR_MEMORY, "out of memory for array %s", name);
    array->name = fin_strdup(name);
    array->type = type;
    array->components = components;
    array->tuples = tuples;
    size_t values = tuples * (size_t)components;
    if (type == FIN_ARRAY_INT)
        array->ints = fin_calloc(values, sizeof *array->ints);
    else
        array->reals = fin_calloc(values, sizeof *array->reals);
    fin_array **items = fin_realloc_array(list->items, list->count + 1, sizeof *items);
    if (!array->name || (!array->ints && !array->reals) || !items) {
        if (items)
            list->items = items;
        fin_array_destroy(&array);
        return fin_error(FIN_ERR_MEMORY, "out of memory for array %s (%zu values)", name, values);
    }
    list->items = items;
    array_list_remove(list, name);
    list->items[list->count++] = array;
    if (out)
        *out = array;
    return FIN_OK;
}

int fin_mesh_add_point_array(fin_mesh *mesh, const char *name, enum fin_array_type type,
                             int components, fin_array **out)
{
    return array_list_add(&mesh->point_data, name, type, components, mesh->n_points, out);
}

int fin_mesh_add_cell_array(fin_mesh *mesh, const char *name, enum fin_array_type type,
                            int components, fin_array **out)
{
    return array_list_add(&mesh->cell_data, name, type, components, mesh->n_cells, out);
}

fin_array *fin_mesh_point_array(const fin_mesh *mesh, const char *name)
{
    return array_list_find(&mesh->point_data, name);
}

fin_array *fin_mesh_cell_array(const fin_mesh *mesh, const char *name)
{
    return array_list_find(&mesh->cell_data, name);
}

void fin_mesh_remove_point_array(fin_mesh *mesh, const char *name)
{
    array_list_remove(&mesh->point_data, name);
}

void fin_mesh_remove_cell_array(fin_mesh *mesh, const char *name)
{
    array_list_remove(&mesh->cell_data, name);
}

static fin_set *set_list_find(const fin_set_list *list, const char *name)
{
    for (size_t i = 0; i < list->count; i++)
        if (strcmp(list->items[i]->name, name) == 0)
            return list->items[i];
    return NULL;
}

static int set_list_add(fin_set_list *list, const char *name, size_t count, const int64_t *ids)
{
    fin_set *set = fin_calloc(1, sizeof *set);
    if (!set)
        return fin_error(FIN_ERR_MEMORY, "out of memory for set %s", name);
    set->name = fin_strdup(name);
    set->count = count;
    set->ids = fin_malloc(count * sizeof *set->ids);
    fin_set **items = fin_realloc_array(list->items, list->count + 1, sizeof *items);
    if (!set->name || !set->ids || !items) {
        if (items)
            list->items = items;
        set_destroy(&set);
        return fin_error(FIN_ERR_MEMORY, "out of memory for set %s", name);
    }
    list->items = items;
    if (count)
        memcpy(set->ids, ids, count * sizeof *ids);
    for (size_t i = 0; i < list->count; i++) {
        if (strcmp(list->items[i]->name, name) == 0) {
            set_destroy(&list->items[i]);
            list->items[i] = set;
            return FIN_OK;
        }
    }
    list->items[list->count++] = set;
    return FIN_OK;
}

int fin_mesh_add_node_set(fin_mesh *mesh, const char *name, size_t count, const int64_t *ids)
{
    return set_list_add(&mesh->node_sets, name, count, ids);
}

int fin_mesh_add_cell_set(fin_mesh *mesh, const char *name, size_t count, const int64_t *ids)
{
    return set_list_add(&mesh->cell_sets, name, count, ids);
}

fin_set *fin_mesh_node_set(const fin_mesh *mesh, const char *name)
{
    return set_list_find(&mesh->node_sets, name);
}

fin_set *fin_mesh_cell_set(const fin_mesh *mesh, const char *name)
{
    return set_list_find(&mesh->cell_sets, name);
}

static int copy_array_list(const fin_array_list *from, fin_array_list *to)
{
    for (size_t i = 0; i < from->count; i++) {
        const fin_array *a = from->items[i];
        fin_array *b;
        FIN_CALL(array_list_add(to, a->name, a->type, a->components, a->tuples, &b));
        size_t values = a->tuples * (size_t)a->components;
        if (a->type == FIN_ARRAY_INT)
            memcpy(b->ints, a->ints, values * sizeof *a->ints);
        else
            memcpy(b->reals, a->reals, values * sizeof *a->reals);
    }
    return FIN_OK;
}

int fin_mesh_copy(const fin_mesh *source, fin_mesh **out)
{
    int status = FIN_OK;
    fin_mesh *mesh = NULL;
    *out = NULL;
    FIN_TRY(fin_mesh_create(&mesh));
    FIN_TRY(fin_mesh_set_points(mesh, source->n_points, source->points));
    for (size_t c = 0; c < source->n_cells; c++)
        FIN_TRY(fin_mesh_add_cell(mesh, (enum fin_cell_type)source->cell_types[c],
                                  fin_mesh_cell_size(source, c), fin_mesh_cell_points(source, c)));
    FIN_TRY(copy_array_list(&source->point_data, &mesh->point_data));
    FIN_TRY(copy_array_list(&source->cell_data, &mesh->cell_data));
    for (size_t i = 0; i < source->node_sets.count; i++) {
        const fin_set *s = source->node_sets.items[i];
        FIN_TRY(fin_mesh_add_node_set(mesh, s->name, s->count, s->ids));
    }
    for (size_t i = 0; i < source->cell_sets.count; i++) {
        const fin_set *s = source->cell_sets.items[i];
        FIN_TRY(fin_mesh_add_cell_set(mesh, s->name, s->count, s->ids));
    }
    json_decref(mesh->metadata);
    mesh->metadata = json_deep_copy(source->metadata);
    if (!mesh->metadata) {
        status = fin_error(FIN_ERR_MEMORY, "out of memory copying metadata");
        goto cleanup;
    }
    *out = mesh;
    mesh = NULL;
cleanup:
    fin_mesh_destroy(&mesh);
    return status;
}

static int validate_arrays(const fin_array_list *list, size_t tuples, const char *kind,
                           const char *where)
{
    for (size_t i = 0; i < list->count; i++) {
        const fin_array *a = list->items[i];
        if (a->tuples != tuples)
            return fin_error(FIN_ERR_INPUT, "%s: %s array %s has %zu tuples, expected %zu",
                             where, kind, a->name, a->tuples, tuples);
        if (a->type == FIN_ARRAY_REAL) {
            size_t values = a->tuples * (size_t)a->components;
            for (size_t k = 0; k < values; k++)
                if (!isfinite(a->reals[k]))
                    return fin_error(FIN_ERR_INPUT, "%s: %s array %s: tuple %zu is not finite",
                                     where, kind, a->name, k / (size_t)a->components);
        }
    }
    return FIN_OK;
}

int fin_mesh_validate(const fin_mesh *mesh, const char *where)
{
    for (size_t p = 0; p < mesh->n_points; p++)
        for (int k = 0; k < 3; k++)
            if (!isfinite(mesh->points[3 * p + (size_t)k]))
                return fin_error(FIN_ERR_INPUT, "%s: point %zu: coordinate is not finite", where, p);
    for (size_t c = 0; c < mesh->n_cells; c++) {
        size_t n = fin_mesh_cell_size(mesh, c);
        unsigned char type = mesh->cell_types[c];
        if ((type == FIN_CELL_TRIANGLE && n != 3) || (type == FIN_CELL_QUAD && n != 4) ||
            (type != FIN_CELL_TRIANGLE && type != FIN_CELL_QUAD))
            return fin_error(FIN_ERR_INPUT, "%s: cell %zu: type %d with %zu points", where, c,
                             (int)type, n);
        const int64_t *ids = fin_mesh_cell_points(mesh, c);
        for (size_t k = 0; k < n; k++) {
            if (ids[k] < 0 || (size_t)ids[k] >= mesh->n_points)
                return fin_error(FIN_ERR_INPUT, "%s: cell %zu: point index %lld out of range [0, %zu)",
                                 where, c, (long long)ids[k], mesh->n_points);
            for (size_t j = 0; j < k; j++)
                if (ids[j] == ids[k])
                    return fin_error(FIN_ERR_INPUT, "%s: cell %zu: point %lld repeated (degenerate cell)",
                                     where, c, (long long)ids[k]);
        }
    }
    FIN_CALL(validate_arrays(&mesh->point_data, mesh->n_points, "point", where));
    FIN_CALL(validate_arrays(&mesh->cell_data, mesh->n_cells, "cell", where));
    for (size_t i = 0; i < mesh->node_sets.count; i++) {
        const fin_set *s = mesh->node_sets.items[i];
        for (size_t k = 0; k < s->count; k++)
            if (s->ids[k] < 0 || (size_t)s->ids[k] >= mesh->n_points)
                return fin_error(FIN_ERR_INPUT, "%s: node set %s: index %lld out of range", where,
                                 s->name, (long long)s->ids[k]);
    }
    for (size_t i = 0; i < mesh->cell_sets.count; i++) {
        const fin_set *s = mesh->cell_sets.items[i];
        for (size_t k = 0; k < s->count; k++)
            if (s->ids[k] < 0 || (size_t)s->ids[k] >= mesh->n_cells)
                return fin_error(FIN_ERR_INPUT, "%s: cell set %s: index %lld out of range", where,
                                 s->name, (long long)s->ids[k]);
    }
    return FIN_OK;
}

int fin_mesh_triangulate(const fin_mesh *mesh, int64_t **triangles, size_t *n_triangles,
                         int64_t **parent)
{
    size_t count = 0;
    for (size_t c = 0; c < mesh->n_cells; c++)
        count += fin_mesh_cell_size(mesh, c) - 2;
    int64_t *tri = fin_malloc(3 * count * sizeof *tri);
    int64_t *from = parent ? fin_malloc(count * sizeof *from) : NULL;
    if (!tri || (parent && !from)) {
        fin_free(tri);
        fin_free(from);
        return fin_error(FIN_ERR_MEMORY, "out of memory triangulating %zu cells", mesh->n_cells);
    }
    size_t t = 0;
    for (size_t c = 0; c < mesh->n_cells; c++) {
        const int64_t *ids = fin_mesh_cell_points(mesh, c);
        size_t n = fin_mesh_cell_size(mesh, c);
        for (size_t k = 1; k + 1 < n; k++) {
            tri[3 * t] = ids[0];
            tri[3 * t + 1] = ids[k];
            tri[3 * t + 2] = ids[k + 1];
            if (from)
                from[t] = (int64_t)c;
            t++;
        }
    }
    *triangles = tri;
    *n_triangles = count;
    if (parent)
        *parent = from;
    return FIN_OK;
}

int fin_mesh_current_points(const fin_mesh *mesh, double **xyz)
{
    double *x = fin_malloc(3 * mesh->n_points * sizeof *x);
    if (!x)
        return fin_error(FIN_ERR_MEMORY, "out of memory for %zu points", mesh->n_points);
    memcpy(x, mesh->points, 3 * mesh->n_points * sizeof *x);
    const fin_array *u = fin_mesh_point_array(mesh, "displacement");
    if (u && u->type == FIN_ARRAY_REAL && u->components == 3)
        for (size_t k = 0; k < 3 * mesh->n_points; k++)
            x[k] += u->reals[k];
    *xyz = x;
    return FIN_OK;
}

int fin_mesh_set_metadata(fin_mesh *mesh, const char *key, json_t *value)
{
    if (!value || json_object_set_new(mesh->metadata, key, value) != 0)
        return fin_error(FIN_ERR_MEMORY, "out of memory setting metadata %s", key);
    return FIN_OK;
}

double fin_mesh_node_areas(const fin_mesh *mesh, const double *x, double *area)
{
    const double *p = x ? x : mesh->points;
    double total = 0.0;
    memset(area, 0, mesh->n_points * sizeof *area);
    for (size_t e = 0; e < mesh->n_cells; e++) {
        size_t m = fin_mesh_cell_size(mesh, e);
        const int64_t *c = fin_mesh_cell_points(mesh, e);
        if (m < 3)
            continue;
        double a = 0.0;
        for (size_t k = 1; k + 1 < m; k++)
            a += fin_geom_triangle_area(p + 3 * c[0], p + 3 * c[k], p + 3 * c[k + 1]);
        for (size_t k = 0; k < m; k++)
            area[c[k]] += a / (double)m;
        total += a;
    }
    return total;
}
