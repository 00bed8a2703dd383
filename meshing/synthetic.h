/* synthetic.h: the geometry of the paper's three synthetic test cases.
 *
 * TC1 membrane: a flat circle of radius R in the plane z = 0, run
 *   counter-clockwise seen from +z (the atrium side).
 * TC2 two leaflets: two annulus arcs of a circle of radius R2 centred on -y
 *   and +y, each spanning 2*half_span; the two leaflets face each other across
 *   the orifice and close onto the line between them (the coaptation line,
 *   the x axis).  With e the unit vector from the axis to the middle of a
 *   leaflet's arc, an annulus point A = along t + out e (t along the chord)
 *   has its ruling, of length L = hypot(out + delta, z_c), to the free-edge
 *   point F = along t + (R2 - H sin(tilt)) e - sqrt(L^2 - (out - R2 + H sin(tilt))^2) e_z:
 *   open, the free edge lies in a vertical plane (the middle ruling has length
 *   H and the tilt); closed, with every ruling straight, it would lie on the
 *   line at depth z_c = chordae_closed_depth, delta = sqrt(H^2 - z_c^2) - R2
 *   past the axis, so the two free edges press on each other along their
 *   whole length.  (A free edge that is the arc moved inward, a conical
 *   leaflet, has to shorten to close and folds onto itself instead.)  One
 *   papillary tip per leaflet below it; chordae from evenly spaced free-edge
 *   points to it, straight when the insertion has moved to the coaptation
 *   line at depth z_c.
 * TC3 mitral valve: saddle-shaped D annulus, phi in [0, 2 pi):
 *     x = CC/2 sin(phi),  y = -d_a cos(phi) (anterior, cos(phi) >= 0) or
 *                             -(SL - d_a) cos(phi) (posterior),
 *     z = h/2 cos(2 phi),  h = saddle_ratio * CC (high points anterior and posterior),
 *   LPS: anterior leaflet at -y, posterior at +y, x > 0 the anterolateral
 *   commissure (AL, phi = pi/2), x < 0 the posteromedial one (PM, phi = -pi/2,
 *   control point 1, where the curves start; they run PM -> anterior -> AL ->
 *   posterior).  Leaflet height along the ruling
 *     H = H_c + (H_mid - H_c) sin^2(pi r), r the relative position in the leaflet
 *   (zero slope at the commissures, so the free edge has no cusp there),
 *   free edge F = A + H (-cos(tilt) e_z + sin(tilt) e_in), e_in the horizontal
 *   unit vector toward the annulus centroid.  Papillary tips below the
 *   commissures; chordae from evenly spaced free-edge points to the nearer tip.
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#ifndef FIN_SYNTHETIC_H
#define FIN_SYNTHETIC_H

#include <stddef.h>

/** Every dimension of the three cases (configs/tcN.ini gives them with sources). */
typedef struct fin_synth_params {
    int test_case;            /**< 1, 2 or 3 */
    int curve_points;         /**< control points per closed curve (per arc for TC2) */
    /* TC1 */
    double radius;            /**< membrane radius, mm */
    /* TC2 */
    double orifice_radius;    /**< annulus circle radius, mm */
    double half_span;         /**< half the angle of each annulus arc, rad */
    double leaflet_height;    /**< annulus to free edge, mm */
    /* TC3 */
    double cc_diameter;       /**< commissural diameter, mm */
    double sl_diameter;       /**< septal-lateral diameter, mm */
    double anterior_depth;    /**< anterior part of the SL diameter (D-shape), mm */
    double saddle_ratio;      /**< annular height / commissural diameter, - */
    double anterior_height;   /**< anterior leaflet height at its middle, mm */
    double posterior_height;  /**< posterior leaflet height at its middle, mm */
    double commissure_height; /**< leaflet height at the commissures, mm */
    /* TC2 and TC3 */
    double tilt;              /**< leaflet inward tilt from the valve axis, rad */
    double papillary_depth;   /**< tips below the annular plane, mm */
    double papillary_radius;  /**< tips' horizontal distance from the axis (TC3: along x), mm */
    double papillary_offset;  /**< TC3: tips' y (posterior shift), mm */
    int chordae;              /**< chordae per leaflet (TC2) / in total (TC3) */
    double chordae_closed_depth; /**< depth below the annular plane at which a chord's insertion
                                      makes it just straight (its rest length), mm */
} fin_synth_params;

/** The defaults of configs/tcN.ini for @p test_case (1..3). */
int fin_synth_params_default(int test_case, fin_synth_params *params);

typedef struct fin_synth_curve {
    char name[32];
    int closed;
    size_t n;
    double *points; /**< 3*n, mm */
} fin_synth_curve;

/** One synthetic case: what a Slicer user would have clicked, plus chordae. */
typedef struct fin_synth_case {
    int test_case;
    size_t n_pairs;                 /**< annulus/free-edge curve pairs (TC1: boundary only) */
    fin_synth_curve annulus[2];
    fin_synth_curve free_edge[2];   /**< unused (n = 0) for TC1 */
    size_t n_commissures;
    char labels[2][8];
    double commissures[6];          /**< on the annulus, mm */
    double commissures_free_edge[6];/**< on the free edge, mm */
    size_t n_tips;
    double tips[6];                 /**< papillary muscle tips, mm */
    size_t n_chordae;
    double *insertions;             /**< 3*n_chordae free-edge points, mm */
    int *chord_tip;                 /**< tip index of each chord */
    double *rest_length;            /**< mm: the reference distance */
    double atrium[3];               /**< unit direction toward the atrium */
} fin_synth_case;

/** Build a case from its parameters. */
int fin_synth_build(const fin_synth_params *params, fin_synth_case **out);
void fin_synth_destroy(fin_synth_case **synth);

#endif /* FIN_SYNTHETIC_H */
