/* setup.h: building the shell model of a case from its mesh and settings,
 * and writing a solver state back into a result mesh.  Shared by
 * finesse-forward (which closes the valve from the reference state) and
 * finesse-enforce (which continues from the forward result with the same
 * loads held), so that both stages build exactly the same model.
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#ifndef FIN_SETUP_H
#define FIN_SETUP_H

#include "config.h"
#include "mesh.h"
#include "model.h"
#include "newton.h"

#include <jansson.h>

/** What fin_setup_model did (for messages and metadata). */
typedef struct fin_setup_info {
    size_t annulus_nodes;      /* nodes constrained on the annulus */
    int annulus_prescribed;    /* 1: moved by the annulus file, 0: pinned */
    double cef_force;          /* N (0: none) */
    double cef_direction[3];   /* unit, toward the ventricle */
    double cef_free_edge_length; /* mm */
    size_t chordae;            /* chordae springs added */
    size_t free_edge_prescribed; /* free-edge nodes moved by --free-edge (0: none) */
    int contact;               /* 1: contact built ([contact] enabled) */
    double contact_penalty;    /* N/mm^3 (MPa/mm) per node: auto penalty x penalty_scale */
    double contact_search_radius; /* mm */
} fin_setup_info;

/** The material of [material] (validated). */
int fin_setup_material(const fin_config *config, fin_material *material);

/**
 * The free-edge displacement of @p path (finesse-annulus --free-edge: point
 * array "free_edge_displacement" or "displacement", 3 components, finite) on
 * the points of @p mesh (read from @p mesh_path, for the message): 3 per
 * point into *@p out (fin_free).  An error naming the file otherwise.
 */
int fin_setup_read_free_edge(const char *path, const fin_mesh *mesh, const char *mesh_path, double **out);

/**
 * The model of @p mesh with the case's section, annulus constraint (pinned,
 * or prescribed from @p annulus_path: point array "annulus_displacement" or
 * "displacement" on the mesh's points), follower pressure and CEF.  Not
 * finalized: the caller adds hooks or constraints and calls
 * fin_model_finalize.  @p mesh_path names the mesh in messages.  With
 * [loads] prescribed_free_edge, the translations of the nodes tagged
 * free_edge (and not annulus) follow the point array "displacement" (or
 * "free_edge_displacement") of @p free_edge_path, a mesh on the same points
 * (e.g. the truth run of a synthetic case), ramped like the annulus.
 */
int fin_setup_model(const fin_config *config, const fin_mesh *mesh, const char *mesh_path,
                    const char *annulus_path, const char *free_edge_path, fin_model **out,
                    fin_setup_info *info);

/**
 * Contact output of the model's current state (no-op without contact):
 * point arrays "contact_gap" (mm) and "contact_pressure" (MPa) on @p out,
 * and a JSON object (*@p json, may be NULL) with the contact area (mm^2),
 * the coaptation length (mm: length of the free-edge segments whose both
 * nodes are in contact), the minimum gap (mm and fraction of the
 * thickness), pair counts, pattern rebuilds and the wall time in search and
 * assembly.
 */
int fin_setup_contact_output(fin_mesh *out, fin_model *model, json_t **json);

/** Newton settings from [solver]. */
void fin_setup_newton_settings(const fin_config *config, fin_newton_settings *settings);

/**
 * Dynamic settings from [solver] (end_time, dt_*, integrator, rho_inf,
 * rayleigh_alpha), [loads] ramp_time and [material] density.  Returns 1 when
 * [solver] analysis = dynamic (then point settings.dynamic at @p dynamic),
 * 0 for a static analysis (@p dynamic zeroed).
 */
int fin_setup_dynamic_settings(const fin_config *config, fin_dynamic_settings *dynamic);

/**
 * Write the model state into @p out (a copy of the model's mesh): point
 * arrays "displacement", "director", "director_reference",
 * "thickness_stretch", cell array "eas_alpha", and the strains of
 * core/strain.h at the current configuration.
 */
int fin_setup_write_state(fin_mesh *out, const fin_model *model);

/**
 * Start the model from a stage result @p result (same mesh): its
 * "displacement", "director" (optional) and "eas_alpha" (optional) arrays.
 */
int fin_setup_read_state(fin_model *model, const fin_mesh *result, const char *path);

/** Solver totals of a Newton result as JSON (wall times, counts, split of the time). */
json_t *fin_setup_totals_json(const fin_newton_result *result, const fin_model *model);
/**
 * Tensions of the model's chordae springs at its current state (N): "springs"
 * (a chord spread over insertion_branches nodes is that many springs),
 * "taut", "total" (sum of the tensions), "min", "max" (over the taut ones),
 * "resultant" (vector sum of the forces on the leaflet nodes) and
 * "tensions" (per spring, in model order); NULL without springs.
 */
json_t *fin_setup_chordae_json(const fin_model *model);
/** The per-step history as a JSON array. */
json_t *fin_setup_history_json(const fin_newton_result *result);

/** FIN_ERR_NUMERIC naming the array and value if any real array holds a non-finite value. */
int fin_setup_check_finite(const fin_mesh *mesh);

#endif /* FIN_SETUP_H */
