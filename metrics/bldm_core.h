/* bldm_core.h: the bidirectional local distance measure (BLDM) and plain
 * point-to-surface distances between two surfaces, callable from tests.
 *
 * Definition (the paper's Appendix A, in words; its algorithm listing's
 * argmax in the backward pre-pass and argmin in the last two lines are typos
 * and are not followed).  For each node p_i of the FE surface:
 *   j      = the target node closest to p_i
 *   ele    = among the target cells containing j, the one whose centroid is
 *            closest to p_i
 *   d_F-Min,i = |(p_i - c_ele) . n_ele|      (projection on the cell normal)
 *   d_B-Max,i = max |q_j - p_i| over the target nodes q_j whose closest FE
 *               node is i (0 if there are none)
 *   BLDM_i = max(d_F-Min,i, d_B-Max,i).
 * Details that the paper leaves open, decided here:
 *   - "closest" compares squared distances dx*dx + dy*dy + dz*dz (in that
 *     order); ties go to the lowest node / cell index;
 *   - target "elements" are the original cells: a triangle's centroid is the
 *     vertex mean and its normal (b - a) x (c - a) normalized; a quad's
 *     centroid is the vertex mean and its normal the bilinear centre normal
 *     (c - a) x (d - b) normalized.  Cells of zero area (no normal) are left
 *     out of the target, and target nodes in no (remaining) cell are not
 *     target nodes;
 *   - FE nodes in no cell are never the closest FE node of a target node
 *     (so their d_B-Max is 0) and are left out of the statistics.
 * The point-to-surface distances use the closest point on the triangles (quads
 * split along their 0-2 diagonal, fin_mesh_triangulate), in both directions;
 * the Hausdorff distance is their maximum over the nodes of both surfaces
 * (vertex-sampled, a lower bound of the continuous one that is exact when the
 * farthest point is a node).
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#ifndef FIN_BLDM_CORE_H
#define FIN_BLDM_CORE_H

#include "mesh.h"

#include <stddef.h>
#include <stdint.h>

/** Everything computed; arrays owned (fin_bldm_result_free). */
typedef struct fin_bldm_result {
    size_t n_fe, n_target;
    double *bldm;               /**< n_fe: max(d_forward, d_backward) (mm) */
    double *d_forward;          /**< n_fe: d_F-Min (mm) */
    double *d_backward;         /**< n_fe: d_B-Max (mm) */
    double *distance_to_target; /**< n_fe: distance to the target surface (mm) */
    int64_t *forward_node;      /**< n_fe: closest target node */
    int64_t *forward_cell;      /**< n_fe: the target cell used for d_F-Min */
    unsigned char *fe_used;     /**< n_fe: 1 if the node is in a cell */
    double *distance_to_fe;     /**< n_target: distance to the FE surface (mm; 0 if unused) */
    int64_t *backward_node;     /**< n_target: closest FE node (-1 if the node is unused) */
    unsigned char *target_used; /**< n_target: 1 if the node is in a non-degenerate cell */
    double hausdorff;           /**< symmetric, over the nodes of both surfaces (mm) */
    size_t fe_used_count, target_used_count;
    size_t target_cells_skipped; /**< zero-area target cells left out */
    double wall_s;              /**< wall time of fin_bldm_compute (s) */
    double cpu_s;               /**< CPU time of the process during it, all threads (s) */
} fin_bldm_result;

/**
 * Compute the BLDM and the distances of surface @p fe at positions @p fe_x
 * (3*fe->n_points, mm) to surface @p target at positions @p target_x.
 * @p fe_name and @p target_name (may be NULL: "FE", "target") name the
 * surfaces in error messages (file names).
 * Errors (FIN_ERR_INPUT): a surface without cells or without usable nodes,
 * non-finite positions (naming the node), cells other than triangles and quads.
 * Runs in parallel (OpenMP) over FE nodes and target nodes.
 */
int fin_bldm_compute(const fin_mesh *fe, const double *fe_x, const char *fe_name, const fin_mesh *target,
                     const double *target_x, const char *target_name, fin_bldm_result *out);

/** Free the arrays of @p result and zero it; accepts a zeroed struct. */
void fin_bldm_result_free(fin_bldm_result *result);

#endif /* FIN_BLDM_CORE_H */
