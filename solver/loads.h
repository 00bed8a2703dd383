/* loads.h: boundary conditions and loads of the forward simulation, set up
 * from the mesh's region tags (mesh.h conventions).
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#ifndef FIN_LOADS_H
#define FIN_LOADS_H

#include "mesh.h"
#include "model.h"

/**
 * 1 for every node tagged @p name (int point array != 0, or in the node set
 * of that name), else 0, into @p flags (n_points, fin_free it).  *count gets
 * the number tagged.  No such array or set: all zero.
 */
int fin_loads_tagged_nodes(const fin_mesh *mesh, const char *name, int **flags, size_t *count);

/**
 * Constrain the displacement (dofs 0-2) of the nodes tagged @p name: to zero
 * (pinned) when @p displacement is NULL, else to displacement[3 node + k]
 * at load factor 1 (ramped).  The director stays free (a pinned edge, not a
 * clamped one).  *count: the nodes constrained.
 */
int fin_loads_constrain_tagged(fin_model *model, const fin_mesh *mesh, const char *name,
                               const double *displacement, size_t *count);

/**
 * Chordae-emulating force: a total @p total_force (N) on the free-edge nodes
 * (tag "free_edge"), each node's share its half of the adjacent free-edge
 * segments' length over the total free-edge length, along the unit normal of
 * the best-fit plane of the annulus nodes (tag "annulus"), oriented toward
 * the ventricle (against the summed FE normals, which point to the atrium).
 * Adds to model->force (allocated if NULL).  @p direction (may be NULL) gets
 * the unit direction used, @p length the free-edge length (mm).
 */
int fin_loads_cef(fin_model *model, const fin_mesh *mesh, double total_force, double direction[3],
                  double *length);

/**
 * The free-edge segments of @p mesh: boundary edges (used by one cell) with
 * both end nodes tagged "free_edge", as node pairs (*segments: 2 per
 * segment, fin_free it; NULL when none).
 */
int fin_loads_free_edge_segments(const fin_mesh *mesh, int64_t **segments, size_t *count);

/**
 * Chordae from the finesse-chordae JSON file @p path: for each chord a
 * tension-only spring (law @p law) from the free_edge node nearest to its
 * "insertion" point to its papillary tip (fixed), rest length the file's
 * "rest_length" or else the reference distance node-tip.  With @p branches
 * > 1 the chord ends in a fan: one spring to each of the @p branches
 * free_edge nodes nearest the insertion point, each with the law's force
 * divided by @p branches and the rest length changed by the difference of
 * its node's reference distance to the tip from the nearest node's (so all
 * branches straighten together in a rigid motion of the free edge).
 * *@p count (may be NULL): the chords read.
 */
int fin_loads_chordae(fin_model *model, const fin_mesh *mesh, const char *path,
                      const fin_spring_law *law, int branches, size_t *count);

#endif /* FIN_LOADS_H */
