/* config_schema.c: THE table of every setting a case file may hold.
 *
 * One line per key, grouped by section.  Each line gives section, key, the
 * default as it would be written in a case file (with its unit), the allowed
 * range in internal units (mm, N, MPa, s, t/mm^3, rad; NULL: any) and the
 * meaning, one sentence for the README's settings table (which is generated
 * from this file by `finesse-settings table`; after editing run
 * pipeline/update-readme-settings).  Defaults are parsed when a config is
 * created: a default that does not parse aborts the program, and the tests
 * create one, so a typo here fails `make test`.
 *
 * Sources of the defaults are given in the comments:
 *   [paper]  reference/finesse-paper.tex (FEBio FINESSE), Sections 2.1-2.3;
 *   [issue N] the project's issue N, where the value was chosen for a test;
 *   [FEBio]  the FEBio 4 user manual's defaults.
 *
 * To add a key: add a line in its section with one of the macros below.
 *   REAL(section, key, dimension, default, range, meaning)
 *   INT(section, key, default, range, meaning)
 *   BOOL(section, key, default, meaning)
 *   TEXT(section, key, default, meaning)
 *   CHOICE(section, key, default, "a|b|c", meaning)
 *   WORDS(section, key, default, "a|b|c", meaning)       comma-separated subset
 *   REALS(section, key, dimension, default, range, meaning) comma-separated list
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#include "config.h"

#include <stddef.h>

#define REAL(s, k, dim, def, range, meaning)                                                      \
    {s, k, FIN_KEY_REAL, FIN_DIM_##dim, def, NULL, meaning, range}
#define INT(s, k, def, range, meaning) {s, k, FIN_KEY_INT, FIN_DIM_NONE, def, NULL, meaning, range}
#define BOOL(s, k, def, meaning) {s, k, FIN_KEY_BOOL, FIN_DIM_NONE, def, NULL, meaning, NULL}
#define TEXT(s, k, def, meaning) {s, k, FIN_KEY_STRING, FIN_DIM_NONE, def, NULL, meaning, NULL}
#define CHOICE(s, k, def, choices, meaning)                                                       \
    {s, k, FIN_KEY_CHOICE, FIN_DIM_NONE, def, choices, meaning, NULL}
#define WORDS(s, k, def, choices, meaning)                                                        \
    {s, k, FIN_KEY_CHOICE_LIST, FIN_DIM_NONE, def, choices, meaning, NULL}
#define REALS(s, k, dim, def, range, meaning)                                                     \
    {s, k, FIN_KEY_REAL_LIST, FIN_DIM_##dim, def, NULL, meaning, range}

/* Common intervals (internal units). */
#define POSITIVE "(0,inf)"
#define NONNEGATIVE "[0,inf)"
#define FRACTION "[0,1]"

const fin_config_key fin_config_schema[] = {
    /* --- [case]: what the case is and where its input files are.  File names are
     * relative to the folder of the case file.  The defaults are the names in
     * ../shared/data/texas-trivalve-1.1 (SlicerHeart exports). */
    TEXT("case", "name", "", "Case name used in reports and figure titles; empty: the case folder's name."),
    CHOICE("case", "kind", "real", "tc1|tc2|tc3|real", "Synthetic test case of the paper (Section 2.3) or a real (image-derived) valve."),
    TEXT("case", "annulus", "annulus_diastole.mrk.json", "Mid-diastolic annulus curve (Slicer markups, closed curve)."),
    TEXT("case", "free_edge", "free_edge_diastole.mrk.json", "Mid-diastolic free-edge curve (Slicer markups)."),
    TEXT("case", "commissures", "commissures.mrk.json", "Commissure points on the annulus (Slicer markups point list)."),
    TEXT("case", "free_edge_commissures", "commissures_free_edge.mrk.json", "Commissure points on the free edge (Slicer markups point list)."),
    TEXT("case", "systolic_annulus", "annulus_systole.mrk.json", "Mid-systolic annulus curve, for the annular displacement (used when [loads] annulus_motion is on)."),
    TEXT("case", "mesh", "", "Existing leaflet mesh to import and tag instead of lofting (e.g. reference.vtk); empty: loft the curves."),
    TEXT("case", "medial_surface", "", "Mid-diastolic medial leaflet surface the loft is pulled onto (paper, Appendix B); empty: none."),
    TEXT("case", "target", "target.vtk", "Mid-systolic target surface for shape enforcement (.vtk/.vtp/.stl/.ply/.vtkhdf)."),
    /* Synthetic cases (finesse-synth, issue 4): the chordae file it writes, and the
     * dimensions of the three test cases.  Defaults are TC3's (configs/tc3.ini gives
     * the sources); configs/tc1.ini and tc2.ini set their own. */
    TEXT("case", "systolic_free_edge", "", "Mid-systolic free-edge curve (closed curve), for a prescribed free-edge motion from images (finesse-annulus --free-edge); empty: none."),
    TEXT("case", "systolic_free_edge_commissures", "", "Commissure points on the mid-systolic free edge (point list); empty: the systolic control points with the numbers of the diastolic control points the free-edge commissures sit on."),
    BOOL("case", "systolic_free_edge_from_target", "no", "Take the mid-systolic free edge from the target surface instead of systolic_free_edge: its longest boundary loop besides the one nearest systolic_annulus, the commissures where it comes nearest the annulus (finesse-annulus --free-edge)."),
    TEXT("case", "systolic_commissures", "", "Commissure points on the mid-systolic annulus (point list); empty: the systolic control points with the numbers of the diastolic control points the commissures sit on."),
    TEXT("case", "chordae", "chordae.json", "Chordae of a synthetic truth run: free-edge insertion points, the papillary tip of each, rest lengths (JSON written by finesse-synth)."),
    INT("case", "curve_points", "40", "[3,10000]", "Control points per synthetic curve (per arc for tc2)."),
    REAL("case", "radius", LENGTH, "10 mm", POSITIVE, "tc1: membrane radius."),
    REAL("case", "orifice_radius", LENGTH, "12 mm", POSITIVE, "tc2: radius of the circle the two annulus arcs lie on."),
    REAL("case", "leaflet_span", ANGLE, "100 deg", "(0,3.1416)", "tc2: angle subtended by each leaflet's annulus arc."),
    REAL("case", "leaflet_height", LENGTH, "16 mm", POSITIVE, "tc2: leaflet height, annulus to free edge, at the middle of each leaflet."),
    REAL("case", "commissural_diameter", LENGTH, "34 mm", POSITIVE, "tc3: commissure-to-commissure annulus diameter."),
    REAL("case", "septal_lateral_diameter", LENGTH, "26 mm", POSITIVE, "tc3: anterior-to-posterior (septal-lateral) annulus diameter."),
    REAL("case", "anterior_depth", LENGTH, "6 mm", POSITIVE, "tc3: part of the septal-lateral diameter in front of the commissural line (the D-shape's flat side)."),
    REAL("case", "annular_height_ratio", NONE, "0.15", NONNEGATIVE, "tc3: saddle height (highest minus lowest annulus point) over the commissural diameter."),
    REAL("case", "anterior_height", LENGTH, "22 mm", POSITIVE, "tc3: anterior leaflet height at its middle."),
    REAL("case", "posterior_height", LENGTH, "13 mm", POSITIVE, "tc3: posterior leaflet height at its middle."),
    REAL("case", "commissure_height", LENGTH, "4 mm", POSITIVE, "tc3: leaflet height at the commissures."),
    REAL("case", "leaflet_tilt", ANGLE, "15 deg", "[0,1.5708)", "tc2, tc3: inward tilt of the open leaflets from the valve axis."),
    REAL("case", "papillary_depth", LENGTH, "22 mm", POSITIVE, "tc2, tc3: papillary muscle tips below the annular plane."),
    REAL("case", "chordae_closed_depth", LENGTH, "6 mm", NONNEGATIVE, "tc2, tc3: depth below the annular plane at which the free edge makes a chord straight (its rest length: slack while open, taut when closed); tc2: also the depth of the closed free edges, which sets the leaflets' ruling lengths."),
    REAL("case", "papillary_radius", LENGTH, "9.5 mm", NONNEGATIVE, "tc2: tips' distance from the axis toward their leaflet; tc3: tips' distance from the axis along the commissural line."),
    REAL("case", "papillary_offset", LENGTH, "2 mm", NULL, "tc3: tips' shift toward the posterior annulus."),
    INT("case", "chordae_count", "24", "[0,10000]", "tc2: chordae per leaflet; tc3: chordae in total (evenly spaced along the free edge)."),

    /* --- [mesh]: lofting and region tags (issue 4). */
    REAL("mesh", "element_size", LENGTH, "1 mm", NONNEGATIVE, "Target element edge length; 0: use the element counts."),
    INT("mesh", "radial_elements", "0", "[0,inf)", "Elements from annulus to free edge; 0: from element_size."),
    INT("mesh", "circumferential_elements", "0", "[0,inf)", "Elements around the annulus; 0: from element_size."),
    REAL("mesh", "commissure_band", LENGTH, "3 mm", NONNEGATIVE, "Arc length on each side of a commissure tagged as commissure region."),
    REAL("mesh", "coaptation_band", LENGTH, "3 mm", NONNEGATIVE, "Width of the band along the free edge tagged as coaptation region."),
    REAL("mesh", "belly_fraction", NONE, "0.5", FRACTION, "Central fraction of each leaflet (radially and along the annulus) tagged as belly region."),
    REAL("mesh", "curve_tolerance", LENGTH, "0.5 mm", POSITIVE, "Largest distance of a commissure point from its curve, and of an imported mesh's annulus nodes from the annulus curve."),
    INT("mesh", "smoothing_iterations", "0", "[0,10000]", "Whole-valve loft: passes of Laplacian smoothing that slide nodes on the lofted surface (kept only if the worst element improves); 0: none."),
    REAL("mesh", "min_scaled_jacobian", NONE, "0.2", "[0,1]", "finesse-loft refuses to write a mesh with a smaller element scaled Jacobian (inverted and degenerate cells always)."),
    REALS("mesh", "atrium_direction", NONE, "", NULL, "Direction toward the atrium as x, y, z (LPS) for the normals; empty: inferred (away from the free edge; tc1: the boundary's right-hand normal)."),

    /* --- [material]: leaflet constitutive law and shell (issue 5).  The paper gives
     * ranges, not values: c0 10-250 kPa, c1 600-4000 kPa, c2 0.1-0.5 (Section 2.3.4).
     * Defaults: c0 100 kPa, c1 2 MPa, c2 0.3, inside those ranges and the values of
     * issue 5's Lee-Sacks balloon check.  k = k_over_c0 * c0 with k_over_c0 = 100
     * gives a small-strain Poisson ratio (3k - 2c0)/(2(3k + c0)) = 0.495: nearly
     * incompressible without making the thickness direction stiff enough to lock
     * (the stability study of issue 5 sweeps 10-1e4).  Thickness 0.39 mm [paper,
     * Section 2.1.1].  Density of soft tissue, about that of water. */
    CHOICE("material", "model", "lee-sacks", "lee-sacks|lee-sacks-uncoupled|neo-hookean|svk", "Leaflet material: coupled or uncoupled isotropic Lee-Sacks, neo-Hookean, St. Venant-Kirchhoff."),
    REAL("material", "c0", STRESS, "100 kPa", POSITIVE, "Lee-Sacks c0 (neo-Hookean-like term)."),
    REAL("material", "c1", STRESS, "2 MPa", NONNEGATIVE, "Lee-Sacks c1 (exponential term)."),
    REAL("material", "c2", NONE, "0.3", NONNEGATIVE, "Lee-Sacks c2 (exponent)."),
    REAL("material", "k_over_c0", NONE, "100", POSITIVE, "Lee-Sacks bulk-like modulus k as a multiple of c0 (used when k is 0)."),
    REAL("material", "k", STRESS, "0 kPa", NONNEGATIVE, "Lee-Sacks bulk-like modulus k; 0: k_over_c0 * c0."),
    REAL("material", "youngs_modulus", STRESS, "1 MPa", POSITIVE, "Young's modulus E of the neo-Hookean and St. Venant-Kirchhoff models."),
    REAL("material", "poisson_ratio", NONE, "0.49", "(-1,0.5)", "Poisson's ratio of the neo-Hookean and St. Venant-Kirchhoff models."),
    REAL("material", "density", DENSITY, "1.0 g/cm^3", NONNEGATIVE, "Mass density (dynamic analysis)."),
    REAL("material", "thickness", LENGTH, "0.39 mm", POSITIVE, "Leaflet thickness (paper, Section 2.1.1)."),
    INT("material", "thickness_points", "2", "[1,10]", "Gauss points through the shell thickness."),
    CHOICE("material", "shell_nodes", "mid-surface", "mid-surface|atrial|ventricular", "Shell surface the mesh nodes lie on (FEBio puts them on one face); pressure acts on that surface."),

    /* --- [loads]: pressure, annulus, chordae substitutes (issue 5).  13.3 kPa =
     * 100 mmHg over 0.05 s [paper, Sections 2.1.1 and 2.2].  The paper finds a CEF
     * of about 6 N best (Section 3.1.3); the default is off because a force would
     * otherwise act in every case, also the chordae-driven truth runs. */
    REAL("loads", "pressure", STRESS, "13.3 kPa", NULL, "Transvalvular pressure on the pressure face (follower load)."),
    REAL("loads", "ramp_time", TIME, "50 ms", POSITIVE, "Time over which pressure, CEF and annulus motion are ramped linearly from zero."),
    CHOICE("loads", "pressure_face", "ventricular", "ventricular|atrial", "Leaflet face the pressure acts on."),
    REAL("loads", "cef_force", FORCE, "0 N", NONNEGATIVE, "Total chordae-emulating force on the free-edge nodes, normal to the annulus plane toward the ventricle; 0: off (paper: about 6 N)."),
    BOOL("loads", "annulus_motion", "no", "Prescribe the annular displacement from finesse-annulus; off: annulus pinned."),
    BOOL("loads", "prescribed_free_edge", "no", "Prescribe the free-edge motion (the paper's other chordae substitute): the free_edge nodes follow the displacement of --free-edge FILE (a synthetic case: its truth run), ramped."),

    /* --- [chordae]: tension-only springs to papillary points: 2000 mN reached
     * between stretches 1.01 and 1.03 [paper, Section 2.1.1, after Ross 2020]. */
    BOOL("chordae", "enabled", "no", "Model chordae as tension-only springs from free-edge nodes to papillary points."),
    REAL("chordae", "force", FORCE, "2000 mN", POSITIVE, "Force of one chord at stretch_taut."),
    REAL("chordae", "stretch_slack", NONE, "1.01", "[1,inf)", "Stretch below which a chord carries no force."),
    REAL("chordae", "stretch_taut", NONE, "1.03", "(1,inf)", "Stretch at which a chord carries force; beyond it the force grows linearly."),
    INT("chordae", "insertion_branches", "1", "[1,16]", "Free-edge nodes each chord is spread over (a fan: the nodes nearest its insertion, each branch with 1/n of the force), so that a chord does not pull on a single node of the mesh."),
    TEXT("chordae", "papillary_points", "papillary.mrk.json", "Papillary muscle tips (Slicer markups point list)."),

    /* --- [solver]: Newton and time stepping (issue 5).  The paper runs FEBio
     * dynamic, steps of at most 1e-4 s and at least 1e-8 s [paper, Section 2.1.1];
     * those are the dynamic defaults here.  The default analysis is static: the
     * mid-systolic shape is the loaded equilibrium, which a static solve reaches
     * directly (a dynamic run over 50 ms without damping ends still oscillating
     * about it); dynamic is for closures whose static path is not unique (free
     * leaflets before they touch).  FEBio's defaults are dtol
     * 0.001, etol 0.01, rtol 0 (off), lstol 0.9, opt_iter 10, max_retries 5
     * [FEBio]; with a consistent tangent Newton converges quadratically, so ours are
     * a factor 10 tighter at the cost of about one iteration, and the residual is
     * checked too (strain targets of issue 7 need |dE1| <= 0.002). */
    CHOICE("solver", "analysis", "static", "static|dynamic", "Static (load stepping to the loaded equilibrium) or implicit dynamic analysis (generalized-alpha over end_time, loads ramped over ramp_time)."),
    REAL("solver", "end_time", TIME, "50 ms", POSITIVE, "End of the forward simulation."),
    REAL("solver", "dt_initial", TIME, "1e-4 s", POSITIVE, "First time step."),
    REAL("solver", "dt_max", TIME, "1e-4 s", POSITIVE, "Largest time step (paper: 1e-4 s)."),
    REAL("solver", "dt_min", TIME, "1e-8 s", POSITIVE, "Smallest time step; a step that fails at it ends the run (paper: 1e-8 s)."),
    INT("solver", "max_iterations", "25", "[1,inf)", "Newton iterations per step before the step is cut."),
    INT("solver", "target_iterations", "10", "[1,inf)", "Iterations per step above which the next step shrinks and below which it grows (FEBio opt_iter)."),
    INT("solver", "max_retries", "16", "[0,inf)", "Cuts of one step before giving up (0: no limit; static_min_step or dt_min also ends it)."),
    INT("solver", "max_steps", "100000", "[1,inf)", "Largest number of steps (a bound on run time)."),
    REAL("solver", "displacement_tolerance", NONE, "1e-4", POSITIVE, "Relative displacement-increment norm for convergence (FEBio dtol 1e-3)."),
    REAL("solver", "residual_tolerance", NONE, "1e-6", NONNEGATIVE, "Residual norm relative to the step's first one; 0: not checked (FEBio rtol 0)."),
    REAL("solver", "energy_tolerance", NONE, "1e-3", NONNEGATIVE, "Relative energy norm for convergence (FEBio etol 1e-2)."),
    BOOL("solver", "refuse_folded_quads", "no", "Cut a step whose converged state has a quad folded at a corner (a dart or bow-tie whose 2x2 Gauss points are all still valid) instead of accepting it; no: accept it, and the strain output flags the cell (cell array folded)."),
    BOOL("solver", "line_search", "yes", "Backtracking line search on the Newton update (also rejects inverted elements)."),
    REAL("solver", "line_search_tolerance", NONE, "0.9", "(0,1]", "Line search acceptance ratio (FEBio lstol 0.9)."),
    CHOICE("solver", "linear_solver", "auto", "auto|cholmod|umfpack", "Sparse direct solver; auto: CHOLMOD for symmetric tangents, UMFPACK otherwise; cholmod: CHOLMOD always, on the symmetric part of an unsymmetric tangent (a follower pressure's: inexact Newton, cheaper factorizations)."),
    INT("solver", "threads", "0", "[0,inf)", "OpenMP threads for assembly; 0: OMP_NUM_THREADS or all cores."),
    CHOICE("solver", "integrator", "generalized-alpha", "newmark|generalized-alpha", "Implicit time integrator of the dynamic analysis."),
    REAL("solver", "rho_inf", NONE, "0.5", FRACTION, "Spectral radius at infinite frequency of generalized-alpha (1: no numerical damping)."),
    REAL("solver", "rayleigh_alpha", RATE, "0 1/s", NONNEGATIVE, "Mass-proportional Rayleigh damping."),
    REAL("solver", "rayleigh_beta", TIME, "0 s", NONNEGATIVE, "Stiffness-proportional Rayleigh damping: not implemented, a value > 0 is refused (use rayleigh_alpha or rho_inf)."),
    CHOICE("solver", "path_following", "none", "none|arc-length", "Path following past limit points: Crisfield arc length (static analysis; pressure and forces scale with the load factor, so no annulus motion)."),
    REAL("solver", "time_limit", TIME, "0 s", NONNEGATIVE, "Wall-clock limit of a run; 0: none."),
    REAL("solver", "static_initial_step", NONE, "0.1", "(0,1]", "First load step of a static analysis, as a fraction of the full load."),
    REAL("solver", "static_min_step", NONE, "1e-6", "(0,1]", "Smallest load step of a static analysis; a step that fails at it ends the run."),
    REAL("solver", "static_max_step", NONE, "0.25", "(0,1]", "Largest load step of a static analysis."),
    /* max_increment: the flat start of a thin membrane overshoots by orders of
     * magnitude in its first Newton update (bending-only stiffness); a 1 mm cap
     * (a tenth of a leaflet) took the 0.05 mm TC1 disc from a failure in step 1 to
     * 1.1 s and the default disc from 2.9 s to 0.42 s (docs/readme/forward.md). */
    REAL("solver", "max_increment", LENGTH, "1 mm", NONNEGATIVE, "Largest nodal displacement change of one Newton update (the update is scaled down beyond it; with contact at most the thickness); 0: no cap."),

    /* --- [contact]: leaflet-leaflet contact (issue 6). */
    BOOL("contact", "enabled", "no", "Frictionless contact between leaflets and of a leaflet with itself."),
    REAL("contact", "penalty_scale", NONE, "10", POSITIVE, "Factor on the automatic contact penalty E / h (MPa/mm; E the material's small-strain Young's modulus, h the thickness): penetration h p / (scale E) under a contact pressure p."),
    REAL("contact", "search_radius", LENGTH, "0 mm", NONNEGATIVE, "Largest distance at which a contact pair is sought; 0: twice the thickness (keep it below exclude_factor x thickness, or a bent sheet touches its own neighbouring faces)."),
    INT("contact", "exclude_rings", "1", "[0,100]", "Rings of faces around a node's own faces that it never contacts."),
    REAL("contact", "exclude_factor", NONE, "3", NONNEGATIVE, "A node never contacts faces reachable from its own through faces within this many mean thicknesses of it (0: off)."),
    BOOL("contact", "augmented", "no", "Augmented-Lagrangian passes after the penalty solution."),
    REAL("contact", "al_tolerance", NONE, "0.1", "(0,1]", "Relative change of the contact multipliers that ends the augmentations."),
    INT("contact", "max_augmentations", "10", "[0,inf)", "Most augmented-Lagrangian passes."),

    /* --- [enforce]: shape enforcement (issue 7, paper Section 2.1.2).  The paper
     * samples the penalty over [0-5] kPa as printed (FEBio's sliding-elastic penalty is a
     * traction per gap, so we read it as kPa/mm) and the AL tolerance over 1e-3 - 1e-1,
     * and leaves the commissures out.  FEBio's default search radius (1 mm) is too small
     * for FINESSE distances, hence 5 mm. */
    REAL("enforce", "penalty", STIFFNESS, "0 kPa/mm", NONNEGATIVE, "Penalty eps of the enforcement traction t = eps g; 0: automatic value times penalty_scale."),
    REAL("enforce", "penalty_scale", NONE, "1", POSITIVE, "Factor on the automatic penalty (about E/h per facet)."),
    BOOL("enforce", "ramp", "yes", "Ramp the penalty in from zero over the enforcement step."),
    BOOL("enforce", "ramp_target", "no", "With ramp: ramp the target in instead of the penalty: the full penalty acts from the start on each point's gap less (1 - ramp) times its gap at the start, as if the target moved from the forward surface to its place; the gaps the traction sees stay small on the way (targets several element sizes away)."),
    REAL("enforce", "duration", TIME, "20 ms", POSITIVE, "Dynamic cases ([solver] analysis = dynamic): length of the enforcement step in time (each augmentation: a quarter of it)."),
    REAL("enforce", "ramp_time", TIME, "10 ms", POSITIVE, "Dynamic cases: time over which the penalty ramps in (with ramp = yes)."),
    REAL("enforce", "search_radius", LENGTH, "5 mm", POSITIVE, "Largest gap along the FE normal at which the target is sought."),
    REAL("enforce", "gap_saturation", LENGTH, "0 mm", NONNEGATIVE, "Gap at which the traction saturates: eps g_s tanh(g / g_s) instead of eps g, so that far-away points pull with at most eps g_s and the normal-rotation part of the tangent (eps g dn/dx) stays bounded; the converged result (small gaps) is the same. 0: off (the paper's linear traction)."),
    BOOL("enforce", "tension", "yes", "Attractive and repulsive traction (the paper's tension flag); off: repulsive only."),
    BOOL("enforce", "augmented", "yes", "Augmented-Lagrangian passes after the penalty solution."),
    REAL("enforce", "al_tolerance", NONE, "0.01", "(0,1]", "Relative change of the multiplier norm that ends the augmentations (paper: 1e-3 to 1e-1)."),
    INT("enforce", "max_augmentations", "20", "[0,inf)", "Most augmented-Lagrangian passes."),
    WORDS("enforce", "omit_regions", "commissure", "commissure|coaptation|belly|annulus", "Regions (comma-separated tags) that get no enforcement traction; empty: none. annulus: the band of annulus_rows rows of faces along the annulus (point tag annulus), where the prescribed annulus and the target's edge can disagree."),
    INT("enforce", "annulus_rows", "1", "[1,inf)", "Rows of faces in the annulus band of omit_regions (1: the faces with a node on the annulus)."),
    CHOICE("enforce", "match_leaflets", "auto", "auto|yes|no", "Pull each leaflet onto its own part of the target: a face seeks only the target triangles of its own leaflet (int cell array leaflet in the mesh and the target; finesse-target writes it, a segmentation with one segment per leaflet can carry it). Where two coapting sheets lie a thickness apart the nearest hit can be the other leaflet's. auto: when both carry the array; yes: an error when one lacks it; no: the nearest hit on any triangle."),
    CHOICE("enforce", "free_edge", "held", "held|slide", "With a prescribed free edge ([loads] prescribed_free_edge): held: its nodes stay where the map put them; slide: each is held on the curve through those places by a penalty (free_edge_penalty_scale) and free to move along it, so that the leaflets, not the arc-length map of finesse-annulus, say where along the systolic edge each node goes. After a CEF run (no prescribed edge), slide with finesse-enforce --free-edge FILE (the pipeline: [pipeline] enforce_free_edge_curve) pulls the free edge onto that file's curve, the pull ramped in with the penalty."),
    REAL("enforce", "free_edge_penalty_scale", NONE, "100", POSITIVE, "With free_edge = slide: the stiffness holding a node on the curve is this times the enforcement penalty times the node's share of its cells' area (N/mm). The Texas healthy valve's edge, which carries the chordal load, stayed 0.22 mm (median) off the curve at 10 and 0.026 mm at 100."),
    CHOICE("enforce", "contact", "forward", "forward|yes|no", "Leaflet contact during the enforcement: forward: as [contact] enabled (the forward run's); no: off for this stage only (the target's sheets keep the leaflets apart where the coaptation band is enforced)."),
    REAL("enforce", "rayleigh_alpha", RATE, "0 1/s", NONNEGATIVE, "Mass-proportional damping of the dynamic enforcement; 0: the forward's [solver] rayleigh_alpha (the Texas runs needed 10x the forward's: its pseudo-foundation rho h alpha / dt must not be small against the penalty)."),

    /* --- [metrics]: BLDM and strain statistics (paper Section 2.3.4, Appendix A). */
    REAL("metrics", "within_tolerance", NONE, "0.03", POSITIVE, "Strain error counted as within tolerance (paper: +-0.03)."),

    /* --- [render]: figures (issue 8).  finesse-render takes its options on the
     * command line (--size, --view, --field, --colormap, --range, --edges); these keys
     * are parsed and checked but no stage reads them yet (said in each description). */
    INT("render", "width", "1600", "[1,16384]", "Not read yet (use finesse-render's options): Figure width in pixels."),
    INT("render", "height", "1200", "[1,16384]", "Not read yet (use finesse-render's options): Figure height in pixels."),
    WORDS("render", "views", "atrial", "atrial|ventricular|side|all", "Not read yet (use finesse-render's options): Views to draw (comma-separated)."),
    TEXT("render", "field", "first_principal_strain", "Not read yet (use finesse-render's options): Point or cell array to color by."),
    CHOICE("render", "colormap", "viridis", "viridis|cividis|coolwarm", "Not read yet (use finesse-render's options): Colormap: perceptually uniform (viridis, cividis) or diverging (coolwarm) for signed errors."),
    REALS("render", "range", NONE, "", NULL, "Not read yet (use finesse-render's options): Color range as min, max; empty: automatic."),
    BOOL("render", "edges", "no", "Not read yet (use finesse-render's options): Draw element edges."),

    /* --- [pipeline]: the per-case chain (issue 9, pipeline/case.mk).  A synthetic
     * case's truth is a forward run with the case's own settings; the FINESSE run
     * starts from a deliberately different forward run, as in issue 7: 0.7x the
     * pressure, and a CEF of 6 N [paper, Section 3.1.3] instead of chordae. */
    REAL("pipeline", "finesse_pressure_factor", NONE, "0.7", NONNEGATIVE, "FINESSE forward run: pressure as a multiple of the case's [loads] pressure (synthetic cases; 1: the true pressure)."),
    CHOICE("pipeline", "finesse_chordae", "cef", "cef|prescribed-free-edge|free-edge-curve|chordae", "FINESSE forward run of a case with chordae: replace them by a CEF, by a prescribed free edge (prescribed-free-edge: the truth's nodal motion; free-edge-curve: mapped from the systolic free-edge curve finesse-target carries from the truth, as an image would show it), or keep them."),
    REAL("pipeline", "finesse_cef_force", FORCE, "6 N", NONNEGATIVE, "CEF of the FINESSE forward run when finesse_chordae is cef (paper: about 6 N)."),
    BOOL("pipeline", "enforce_free_edge_curve", "no", "After a CEF forward run (finesse_chordae = cef; a real case without prescribed_free_edge): map the systolic free edge (finesse-annulus --free-edge: a synthetic case's curve from its truth, a real case's [case] systolic_free_edge, or with systolic_free_edge_from_target the target's boundary) and let the enforcement pull the free edge onto it ([enforce] free_edge = slide), the forward run keeping its CEF and contact."),
    TEXT("pipeline", "finesse_set", "", "Further overrides of the FINESSE forward run, 'section.key=value; ...'."),
    TEXT("pipeline", "truth_set", "", "Overrides of a synthetic case's truth forward run, 'section.key=value; ...'."),
    REAL("pipeline", "target_noise", LENGTH, "0 mm", NONNEGATIVE, "Synthetic target: Gaussian noise along the normals (standard deviation)."),
    INT("pipeline", "target_seed", "1", "[0,inf)", "Synthetic target: noise seed."),
    BOOL("pipeline", "target_remesh", "yes", "Synthetic target: remeshed so that no FE node lies on it (no inverse crime)."),
    INT("pipeline", "study_samples", "8", "[1,10000]", "Studies (make study-*): uniform samples per swept parameter."),
    INT("pipeline", "study_seed", "1", "[0,inf)", "Studies: seed of the uniform samples."),

    {NULL, NULL, FIN_KEY_REAL, FIN_DIM_NONE, NULL, NULL, NULL, NULL},
};
