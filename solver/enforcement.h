/* enforcement.h: shape enforcement over a whole shell model (paper Section
 * 2.1.2): the target surface, the per-Gauss-point gap and multiplier state,
 * the penalty (automatic scale), its ramp, the omitted regions, the
 * augmented-Lagrangian update and the assembly into the model's residual and
 * tangent.  The face kernel is enforce_gap.h.
 *
 * Automatic penalty (FEBio's sliding-elastic auto penalty, per facet
 * eps = A / (V S_nnnn) with V = A h and S_nnnn = 1/E for an isotropic
 * material):  eps_auto = E / h, E the small-strain Young's modulus of the
 * section's material (fin_material_small_strain) and h its thickness; the
 * penalty used is penalty_scale * eps_auto unless an absolute penalty is set.
 *
 * Ramp: during the enforcement step the penalty is ramp(t) * eps with
 * ramp(t) = t (pseudo-time t in [0, 1]) when ramping is on, else 1.
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#ifndef FIN_ENFORCEMENT_H
#define FIN_ENFORCEMENT_H

#include "bvh.h"
#include "enforce_gap.h"
#include "mesh.h"
#include "model.h"

#include <stddef.h>

typedef struct fin_enforcement_settings {
    double penalty;        /* MPa/mm; 0: penalty_scale * automatic */
    double penalty_scale;  /* - */
    int ramp;              /* ramp the penalty in over the step */
    double search_radius;  /* mm */
    int tension;           /* 1: attractive and repulsive; 0: only g < 0 */
    double gap_saturation; /* mm: traction eps g_s tanh(g / g_s); 0: eps g */
    int ramp_target;       /* with ramp: ramp the target in (full eps on g - (1 - r) g_0), not eps */
    int annulus_rows;      /* rows of faces in the "annulus" omitted region (>= 1) */
    int match_leaflets;    /* 1: each face seeks only the target triangles of its own leaflet
                              (int cell array "leaflet" in mesh and target); 0: all of them;
                              -1 (auto): 1 when both carry the array */
} fin_enforcement_settings;

typedef struct fin_enforcement {
    fin_mesh *target;          /* the target surface (owned) */
    int64_t *triangles;        /* its triangles (3 per triangle) */
    size_t n_triangles;
    fin_bvh *bvh;              /* over all triangles (no leaflet matching) */
    fin_enforce_target query;
    /* leaflet matching (n_groups > 0): the triangles sorted by leaflet label, group g
     * the triangles [group_start[g], group_start[g + 1]) with its own BVH; each face
     * queries the group of its leaflet (face_group, -1: no target triangle of it) */
    size_t n_groups;
    int *group_label;
    size_t *group_start;
    fin_bvh **group_bvh;
    int *face_group;
    size_t n_faces;            /* = model elements */
    unsigned char *active;     /* per face: 1 enforced, 0 omitted */
    fin_enforce_point *points; /* 4 per face */
    double penalty;            /* eps at full ramp (MPa/mm) */
    double penalty_auto;       /* E/h (MPa/mm) */
    int ramp;
    int ramp_target;           /* ramp the target in instead of the penalty */
    int gaps_recorded;         /* the starting gaps g_0 are in points[].gap_start */
    int tension;
    /* last assembly */
    double ramp_factor;
    long hits;                 /* Gauss points with a hit */
    long misses;               /* active Gauss points without a hit */
    long switches;             /* Gauss points whose hit changed: another triangle, or hit <-> none */
    double seconds_search;     /* time in ray queries and face kernels (s) */
} fin_enforcement;

/**
 * Read the target surface @p target_path (any supported format), build its
 * BVH, and mark the faces of @p mesh (the model's mesh) whose cell arrays in
 * @p omit_regions (comma-separated tag names; "" none) are non-zero as omitted.
 */
int fin_enforcement_create(const fin_mesh *mesh, const fin_model *model, const char *target_path,
                           const char *omit_regions, const fin_enforcement_settings *settings,
                           fin_enforcement **out);
void fin_enforcement_destroy(fin_enforcement **enforcement);

/**
 * Add the enforcement traction at @p state (the model's 6n dofs) and
 * pseudo-time @p time to the residual @p R (n_eq; R = f_int - f_ext, so the
 * traction is subtracted) and, if @p tangent, its derivative to model->K.
 * Signature of fin_model's extra-assembly hook.
 */
int fin_enforcement_assemble(void *enforcement, const fin_model *model, const double *state,
                             double time, double *R, int tangent);

/**
 * Augmented-Lagrangian update of every active point's multiplier,
 * lambda <- lambda + eps g, at the full penalty; returns in @p change the
 * relative change of the multiplier norm ||lambda_new - lambda_old|| / ||lambda_new||.
 */
void fin_enforcement_augment(fin_enforcement *enforcement, double *change);

/**
 * Per-node fields of the last assembly: gap (mm, area-weighted mean of the
 * node's Gauss points with a hit; 0 where none) and normal traction (MPa),
 * and the omitted-region mask per node (1 if every face of the node is omitted).
 */
int fin_enforcement_node_fields(const fin_enforcement *enforcement, const fin_model *model,
                                double *gap, double *traction, int *omitted);

/** Area-weighted RMS gap (mm) of the last assembly over the active points with a hit. */
double fin_enforcement_gap_rms(const fin_enforcement *enforcement);

/** Gap statistics of the last assembly over the active points with a hit. */
void fin_enforcement_gap_stats(const fin_enforcement *enforcement, double *median_abs,
                               double *max_abs);

/** fin_model_hook_switches_fn: the last assembly's switches. */
long fin_enforcement_switches(void *enforcement);
/** fin_model_hook_freeze_fn: fix (on = 1) every Gauss point's target triangle. */
void fin_enforcement_freeze(void *enforcement, int on);

#endif /* FIN_ENFORCEMENT_H */
