/* mesh.h: the mesh container every stage reads and writes.
 *
 * A mesh is a set of points (double, mm, in the internal LPS frame) and
 * mixed triangle/quad cells stored as VTK stores them (offsets, connectivity,
 * VTK cell type ids), with named point and cell arrays (int or double, any
 * number of components), named node and cell sets (index lists), and a
 * metadata dictionary (a jansson JSON object: settings, timings, provenance,
 * convergence history) that every stage carries forward into its output.
 *
 * Conventions shared by all stages:
 *   - A stage result holds the reference (diastolic) configuration as points
 *     and the deformed one as the point array "displacement" (3 components,
 *     mm): x = X + u.  Other state (directors, velocities) is point data too.
 *   - Region tags are int arrays: cell array "leaflet" (1, 2, ...), point
 *     arrays "annulus", "free_edge" (0/1), cell arrays "commissure",
 *     "coaptation", "belly" (0/1).  Node/cell sets of the same names may exist.
 *   - Internal frame: LPS (what 3D Slicer writes since 4.11).  Readers convert
 *     RAS input to LPS (x, y negated) and record the input frame in
 *     metadata "input_space"; writers convert back when asked.
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#ifndef FIN_MESH_H
#define FIN_MESH_H

#include <jansson.h>
#include <stddef.h>
#include <stdint.h>

/** VTK cell type ids of the cells we keep. */
enum fin_cell_type {
    FIN_CELL_TRIANGLE = 5,
    FIN_CELL_QUAD = 9
};

/** Element type of an array. */
enum fin_array_type {
    FIN_ARRAY_INT = 1,  /**< int (32-bit) values in .ints */
    FIN_ARRAY_REAL = 2  /**< double values in .reals */
};

/** A named array of tuples, one tuple per point or per cell. */
typedef struct fin_array {
    char *name;
    enum fin_array_type type;
    int components;  /**< values per tuple (1 scalar, 3 vector, ...) */
    size_t tuples;   /**< number of tuples (points or cells) */
    int *ints;       /**< tuples*components values when type == FIN_ARRAY_INT */
    double *reals;   /**< tuples*components values when type == FIN_ARRAY_REAL */
} fin_array;

/** A growable list of arrays (owned). */
typedef struct fin_array_list {
    size_t count;
    fin_array **items;
} fin_array_list;

/** A named set of point or cell indices. */
typedef struct fin_set {
    char *name;
    size_t count;
    int64_t *ids;
} fin_set;

typedef struct fin_set_list {
    size_t count;
    fin_set **items;
} fin_set_list;

typedef struct fin_mesh {
    size_t n_points;
    double *points;             /**< 3*n_points coordinates, mm, LPS */
    size_t n_cells;
    int64_t *offsets;           /**< n_cells+1 offsets into connectivity */
    int64_t *connectivity;      /**< offsets[n_cells] point indices */
    unsigned char *cell_types;  /**< n_cells VTK type ids (enum fin_cell_type) */
    fin_array_list point_data;
    fin_array_list cell_data;
    fin_set_list node_sets;
    fin_set_list cell_sets;
    json_t *metadata;           /**< JSON object, never NULL for a created mesh */
    size_t cell_capacity;       /**< internal: allocated cells */
    size_t connectivity_capacity; /**< internal: allocated connectivity entries */
} fin_mesh;

/** Create an empty mesh (no points, no cells, empty metadata object). */
int fin_mesh_create(fin_mesh **out);
/** Free a mesh and everything it owns; accepts NULL and *mesh == NULL; sets *mesh = NULL. */
void fin_mesh_destroy(fin_mesh **mesh);
/** Deep copy. */
int fin_mesh_copy(const fin_mesh *source, fin_mesh **out);

/** Replace the points by a copy of @p xyz (3*n values, mm). */
int fin_mesh_set_points(fin_mesh *mesh, size_t n, const double *xyz);
/** Append one cell of @p type with @p n point ids (3 for triangles, 4 for quads). */
int fin_mesh_add_cell(fin_mesh *mesh, enum fin_cell_type type, size_t n, const int64_t *ids);
/** Number of points of cell @p cell. */
static inline size_t fin_mesh_cell_size(const fin_mesh *mesh, size_t cell)
{
    return (size_t)(mesh->offsets[cell + 1] - mesh->offsets[cell]);
}
/** Point ids of cell @p cell (fin_mesh_cell_size of them). */
static inline const int64_t *fin_mesh_cell_points(const fin_mesh *mesh, size_t cell)
{
    return mesh->connectivity + mesh->offsets[cell];
}

/**
 * Add (or replace) a zero-filled point array.  @p out (may be NULL) receives
 * the array, owned by the mesh.
 */
int fin_mesh_add_point_array(fin_mesh *mesh, const char *name, enum fin_array_type type,
                             int components, fin_array **out);
/** Add (or replace) a zero-filled cell array. */
int fin_mesh_add_cell_array(fin_mesh *mesh, const char *name, enum fin_array_type type,
                            int components, fin_array **out);
/** The point array called @p name, or NULL. */
fin_array *fin_mesh_point_array(const fin_mesh *mesh, const char *name);
/** The cell array called @p name, or NULL. */
fin_array *fin_mesh_cell_array(const fin_mesh *mesh, const char *name);
/** Remove a point or cell array by name (no-op if absent). */
void fin_mesh_remove_point_array(fin_mesh *mesh, const char *name);
void fin_mesh_remove_cell_array(fin_mesh *mesh, const char *name);

/** Add (or replace) a node set / cell set with a copy of @p ids. */
int fin_mesh_add_node_set(fin_mesh *mesh, const char *name, size_t count, const int64_t *ids);
int fin_mesh_add_cell_set(fin_mesh *mesh, const char *name, size_t count, const int64_t *ids);
fin_set *fin_mesh_node_set(const fin_mesh *mesh, const char *name);
fin_set *fin_mesh_cell_set(const fin_mesh *mesh, const char *name);

/**
 * Check the mesh: finite coordinates, cell sizes that match their types,
 * indices in range, array tuple counts that match, set indices in range.
 * @p where names the source in the error message (a file name).
 */
int fin_mesh_validate(const fin_mesh *mesh, const char *where);

/**
 * Triangles of the mesh: each triangle as is, each quad split along its
 * 0-2 diagonal.  @p triangles receives 3*n ids (fin_free it), @p parent
 * (may be NULL) the cell each triangle came from.
 */
int fin_mesh_triangulate(const fin_mesh *mesh, int64_t **triangles, size_t *n_triangles,
                         int64_t **parent);

/** Current positions x = X + displacement (3*n_points, fin_free it); X if no "displacement". */
int fin_mesh_current_points(const fin_mesh *mesh, double **xyz);

/**
 * Each node's share of its cells' area at positions @p x (3*n_points, mm;
 * NULL: the mesh's points) into @p area (n_points, mm^2): 1/m of each cell of
 * m >= 3 nodes it belongs to, a cell's area that of its triangle fan from its
 * first node (a quad: its two triangles over the 0-2 diagonal).  Lines and
 * vertices have no area.  Returns the total area.
 */
double fin_mesh_node_areas(const fin_mesh *mesh, const double *x, double *area);

/** Set metadata[key] = value (steals the reference to @p value). */
int fin_mesh_set_metadata(fin_mesh *mesh, const char *key, json_t *value);

/** Free an array and its data (used by readers building arrays by hand). */
void fin_array_destroy(fin_array **array);

#endif /* FIN_MESH_H */
