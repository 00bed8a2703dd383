/* strain.h: in-plane Green-Lagrange strain of a shell mid-surface between two
 * configurations with the same topology.
 *
 * For a triangle (linear) or quad (bilinear) cell with reference points X and
 * current points x, at parametric point (xi, eta): covariant base vectors
 * G_a = dX/dxi_a, g_a = dx/dxi_a; the surface strain E_ab = (g_a.g_b - G_a.G_b)/2
 * expressed in an orthonormal reference tangent basis gives a 2x2 symmetric
 * tensor whose eigenvalues are E1 >= E2 (first and second principal in-plane
 * Green-Lagrange strain); the area ratio is |g_1 x g_2| / |G_1 x G_2|.
 * Nodal values average the cell-centre tensors of the cells around a node
 * (area weighted, in a common frame per node) before taking eigenvalues.
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#ifndef FIN_STRAIN_H
#define FIN_STRAIN_H

#include "mesh.h"

typedef struct fin_surface_strain {
    double E1, E2;        /**< principal in-plane Green-Lagrange strains, E1 >= E2 */
    double direction1[3]; /**< unit reference-configuration direction of E1 */
    double direction2[3]; /**< unit reference-configuration direction of E2 */
    double area_ratio;    /**< current / reference area */
} fin_surface_strain;

/** Strain of one cell (@p n = 3 or 4 points, 3 coordinates each) at (xi, eta). */
int fin_strain_at(int n, const double *reference, const double *current, double xi, double eta,
                  fin_surface_strain *out);

/**
 * Strain of every cell of @p mesh (points = reference) to @p current
 * (3*n_points): writes cell arrays "E1", "E2", "area_ratio", "E1_direction"
 * (3 comps, at the cell centre), "E1_gauss" (4 values per cell: the 2x2 Gauss
 * points of quads; triangles repeat their constant value), and point arrays
 * "E1", "E2" (nodal averages).  Inverted or degenerate cells are an error
 * naming the cell.
 * Also written (additions): cell arrays "E2_direction" (3 comps), "E2_gauss"
 * (4 values); point arrays "area_ratio", "E1_direction", "E2_direction"
 * (3 comps, in the node's tangent plane; each cell tensor is carried into
 * that plane by the smallest rotation from the cell normal to the node
 * normal before averaging).  Gauss point order: (xi, eta) =
 * (-g,-g), (g,-g), (g,g), (-g,g), g = 1/sqrt(3).  Nodes in no cell get 0.
 * Degenerate: a reference cell with |G1 x G2| <= 1e-12 |G1| |G2| or a current
 * one collapsed the same way (FIN_ERR_NUMERIC); inverted: a reference quad
 * whose corner normal turns against its centre normal (bow-tie or fold).  A
 * current quad folded at a corner only (1) or with the normal at a Gauss point
 * turned against the centre's (2: a bow-tie, or a pleat the shell's directors
 * followed) is written -- its metric and strain are defined -- flagged in cell
 * array "folded" (int), and counted in one warning.  A cell turned over as a
 * whole (a rigid half turn) is fine.
 */
int fin_strain_mesh(fin_mesh *mesh, const double *current);

#endif /* FIN_STRAIN_H */
