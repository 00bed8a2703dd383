/* quality.h: element quality of triangle/quad shell meshes.
 *
 * Per element (Knupp 2001; Verdict manual, Stimpson et al. 2007, for quads):
 *   edge lengths          min and max over the mesh, mm
 *   aspect ratio          longest / shortest edge of the element (1 = best)
 *   scaled Jacobian       min over corners of (e1 x e2) . n / (|e1| |e2|), with
 *                         n the element normal (quads: cross product of the
 *                         diagonals; triangles: scaled by 2/sqrt(3) so an
 *                         equilateral one gives 1); 1 = right angles, <= 0 inverted
 *   skew (quads)          |X1 . X2| of the unit principal axes
 *                         X1 = (p1 - p0) + (p2 - p3), X2 = (p2 - p1) + (p3 - p0); 0 = best
 * Orientation consistency: every interior edge must be traversed in opposite
 * directions by its two cells.
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#ifndef FIN_QUALITY_H
#define FIN_QUALITY_H

#include "mesh.h"

#include <jansson.h>

typedef struct fin_mesh_quality {
    size_t n_cells, n_quads, n_triangles, n_points;
    double min_edge;            /**< mm */
    double max_edge;            /**< mm */
    double max_aspect;          /**< - */
    double mean_aspect;         /**< - */
    double min_scaled_jacobian; /**< - */
    double max_skew;            /**< - (quads only; 0 without quads) */
    size_t worst_cell;          /**< cell with the smallest scaled Jacobian */
    size_t n_inverted;          /**< cells with a corner scaled Jacobian <= 0 */
    size_t n_degenerate;        /**< cells with an edge shorter than 1e-9 of the longest */
    size_t n_inconsistent;      /**< interior edges both cells traverse the same way */
    size_t n_nonmanifold;       /**< edges shared by more than two cells */
    double area;                /**< mm^2 */
} fin_mesh_quality;

/** Compute the quality figures of @p mesh. */
int fin_mesh_quality_compute(const fin_mesh *mesh, fin_mesh_quality *quality);
/** The figures as a JSON object (for metadata). */
json_t *fin_mesh_quality_to_json(const fin_mesh_quality *quality);
/** One-paragraph report on stdout (fin_info). */
void fin_mesh_quality_print(const fin_mesh_quality *quality);
/**
 * Refuse a mesh with inverted or degenerate cells, or a scaled Jacobian below
 * @p min_scaled_jacobian: FIN_ERR_NUMERIC naming @p where and the worst cell.
 */
int fin_mesh_quality_check(const fin_mesh_quality *quality, double min_scaled_jacobian,
                           const char *where);

/** Unnormalised normal of cell @p cell (area vector for triangles; diagonal cross product / 2 for quads). */
void fin_cell_normal(const fin_mesh *mesh, size_t cell, double normal[3]);
/** Centroid (corner average) of cell @p cell. */
void fin_cell_centroid(const fin_mesh *mesh, size_t cell, double centroid[3]);

/**
 * Edges of the mesh: @p n_edges undirected edges sorted by (a, b), a < b,
 * each with up to two cells (cell[1] = -1 for boundary edges; a third cell
 * is counted in @p nonmanifold).  @p same_direction counts interior edges
 * traversed the same way by both cells.  Free with fin_free(*edges).
 */
typedef struct fin_edge {
    int64_t a, b;
    int64_t cell[2];
    int forward[2]; /**< 1 if the cell traverses a -> b */
} fin_edge;
int fin_mesh_edges(const fin_mesh *mesh, fin_edge **edges, size_t *n_edges, size_t *nonmanifold);

#endif /* FIN_QUALITY_H */
