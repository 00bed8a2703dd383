/* model.h: the discrete shell model: nodes, dofs, constraints, element sets
 * with their sections, loads, and the (OpenMP) assembly of residual and
 * tangent.
 *
 * Dofs: 6 per node, (u_x, u_y, u_z) displacement of the nodal surface (mm)
 * and (w_x, w_y, w_z) director update (-).  The state vector holds all 6n
 * dofs; equation numbers eq[6n] are >= 0 for free dofs and -1 for
 * constrained ones, whose value is lambda * prescribed[dof] at load factor
 * lambda.  External loads at load factor lambda: follower pressure
 * lambda * pressure on the flagged elements, nodal forces lambda * force,
 * and tension-only springs (not scaled).  Residual R = f_int - f_ext
 * (free equations), tangent K = dR/dq.  Contact (model->contact, set with
 * fin_model_set_contact) adds its penalty residual and tangent; its pair set
 * is searched at every assembly and the tangent pattern rebuilt when an
 * active pair is not in it (the linear solver sees the new pattern and
 * redoes its symbolic analysis).
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#ifndef FIN_MODEL_H
#define FIN_MODEL_H

#include "contact.h"
#include "material.h"
#include "mesh.h"
#include "shell.h"
#include "sparse.h"
#include "spring.h"

#include <stddef.h>
#include <stdint.h>

/** A spring from a node to a fixed point or to another node (node_b >= 0). */
typedef struct fin_model_spring {
    int64_t node;          /* node index */
    int64_t node_b;        /* second node, or -1 for the fixed point */
    double anchor[3];      /* fixed point (mm) when node_b < 0 */
    double rest_length;    /* mm */
    fin_spring_law law;
} fin_model_spring;

struct fin_model;

/**
 * Extra terms assembled after the elements (shape enforcement, contact): add
 * to @p R (n_eq, R = f_int - f_ext; may be NULL) and, if @p tangent, into
 * model->K (within its pattern); @p time is the load factor.
 */
typedef int (*fin_model_hook_fn)(void *context, const struct fin_model *model, const double *state,
                                 double time, double *R, int tangent);

#define FIN_MODEL_MAX_HOOKS 4

/**
 * Optional pairing control of a hook whose residual depends on a search (the
 * enforcement's ray hits): how many of its pairs changed partner in the last
 * assembly, and fixing the partners (on = 1) for the rest of a Newton attempt.
 */
typedef long (*fin_model_hook_switches_fn)(void *context);
typedef void (*fin_model_hook_freeze_fn)(void *context, int on);

typedef struct fin_model_hook {
    fin_model_hook_fn assemble;
    void *context;
    int unsymmetric; /* 1 if its tangent may be unsymmetric */
    fin_model_hook_switches_fn switches; /* may be NULL */
    fin_model_hook_freeze_fn freeze;     /* may be NULL */
} fin_model_hook;

/** A section: shell settings and its material. */
typedef struct fin_model_section {
    fin_shell_section shell; /* material callback is set by the model */
    fin_material material;
} fin_model_section;

typedef struct fin_model {
    size_t n_nodes;
    double *X;             /* 3n reference nodal points (mm) */
    double *D;             /* 3n reference unit directors */
    size_t n_elements;
    int64_t *conn;         /* 4 per element; triangles as a b c c */
    int *element_section;  /* per element */
    size_t n_sections;
    fin_model_section *sections;
    double *alpha;         /* per element: EAS parameter of the last accepted state */
    double *alpha_trial;   /* per element: from the last assembly */
    double *state;         /* 6n dofs */
    int64_t *eq;           /* 6n equation numbers, -1 constrained */
    double *prescribed;    /* 6n values at load factor 1 for constrained dofs */
    size_t n_eq;
    double pressure;       /* MPa at load factor 1 (along the element normal) */
    unsigned char *pressure_on; /* per element (1: loaded); NULL: every element */
    double *force;         /* 6n nodal forces at load factor 1 (N), NULL if none */
    size_t n_springs;
    fin_model_spring *springs;
    fin_sparse *K;         /* tangent with the pattern of the free equations */
    int threads;           /* OpenMP threads for assembly (0: default) */
    size_t n_hooks;
    fin_model_hook hooks[FIN_MODEL_MAX_HOOKS];
    int hold_loads;        /* 1: pressure, forces and prescribed dofs stay at load factor 1
                              whatever the pseudo-time, which then only drives the hooks
                              (the enforcement step continues a closed valve) */
    fin_contact *contact;  /* contact (contact.h), NULL when the case has none; owned */
    double *contact_x;     /* 3n current positions handed to the contact search */
    double contact_energy; /* N mm, at the last assembly */
    long contact_rebuilds; /* tangent pattern rebuilds for a new contact pair set */
    /* Work bookkeeping (fin_model_track_external_force): the forces of the last
     * assembly with a residual that have no potential in the stored energy --
     * follower pressure, nodal forces (CEF), hooks -- as forces on the body
     * (n_eq, so R = f_internal + f_contact - f_springs - external_force); NULL
     * when not tracked.  hook_scratch: R before the hooks (n_eq). */
    double *external_force;
    double *hook_scratch;
    /* counters */
    long assemblies;
    double seconds_assembly;
} fin_model;

/** Outputs of one assembly besides R, K and energy. */
typedef struct fin_assembly_info {
    int64_t failed_element;    /* first element whose evaluation failed, -1 if none */
    int64_t worst_element;     /* element with the smallest det F */
    double min_jacobian_ratio; /* its det F */
    double force_scale;        /* sqrt(sum of |element internal force|^2) (N): round-off scale of R */
} fin_assembly_info;

/**
 * Create a model from the quad/triangle cells of @p mesh with one section
 * (index 0, to be set by the caller) and reference directors from the
 * area-weighted nodal normals of the cells (x,xi x x,eta at the centre: the
 * mesh's own orientation).  All dofs free, no loads.
 */
int fin_model_create(const fin_mesh *mesh, fin_model **out);
void fin_model_destroy(fin_model **model);

/** Set section @p index (grown as needed) and assign it to elements with section[e] == index. */
int fin_model_set_section(fin_model *model, size_t index, double thickness, double node_offset,
                          int thickness_points, const fin_material *material);

/** Constrain dof @p dof (0..5) of @p node to @p value at load factor 1. */
void fin_model_fix(fin_model *model, size_t node, int dof, double value);

/** Add a spring (copied). */
int fin_model_add_spring(fin_model *model, const fin_model_spring *spring);

/** Add an assembly hook (at most FIN_MODEL_MAX_HOOKS). */
int fin_model_add_hook(fin_model *model, fin_model_hook_fn assemble, void *context, int unsymmetric);
/** Give the last added hook its pairing control (see fin_model_hook). */
void fin_model_set_hook_pairing(fin_model *model, fin_model_hook_switches_fn switches,
                                fin_model_hook_freeze_fn freeze);
/**
 * Pairs that changed partner in the last assembly: contact pairs that kept
 * their activity but changed triangle, and the hooks' switches.
 */
long fin_model_pairing_switches(const fin_model *model);
/**
 * Keep model->external_force from now on (after fin_model_finalize): the
 * dynamic analysis integrates its work for the energy balance.
 */
int fin_model_track_external_force(fin_model *model);

/** Fix (on = 1) or release every partner choice: contact triangles and hooks. */
void fin_model_freeze_pairing(fin_model *model, int on);

/**
 * Give the model contact (ownership of @p contact passes to the model, also
 * on failure).  Call before fin_model_finalize.  The contact acts on the
 * translations of all nodes (contact.h: mid-surface nodes, node_offset 0).
 */
int fin_model_set_contact(fin_model *model, fin_contact *contact);

/**
 * Accept the contact state of the last assembly (fin_contact_accept: the
 * sides and faces of the pairs, tree rebuilt).  No-op without contact.
 */
int fin_model_accept_contact(fin_model *model);
/** The contact search alone at @p state (no assembly); FIN_OK without contact. */
int fin_model_update_contact(fin_model *model, const double *state);

/** Number the free equations and build the tangent pattern; call after constraints. */
int fin_model_finalize(fin_model *model);

/** Set the constrained dofs of @p state to lambda * prescribed. */
void fin_model_apply_constraints(const fin_model *model, double *state, double lambda);

/**
 * Assemble at @p state and load factor @p lambda: residual R (n_eq, may be
 * NULL), tangent into model->K if @p tangent, and the stored energy (N mm:
 * shells, chordae springs and contact; may be NULL).  With R and a tracked
 * external force, model->external_force too.  EAS parameters start from model->alpha and go to
 * model->alpha_trial.  A failing element (inverted, material out of range)
 * gives FIN_ERR_NUMERIC with no message; info names it.
 */
int fin_model_assemble(fin_model *model, const double *state, double lambda, double *R,
                       int tangent, double *energy, fin_assembly_info *info);

/**
 * Director predictor: set the free director dofs of @p state from its
 * translations: d_a = n_a (A0_a / A_a)^kappa, with n_a the unit nodal normal
 * and A_a / A0_a the area ratio of the nodal surface around node a (both
 * area-weighted over the adjacent cells), kappa = nu / (1 - nu) with the
 * small-strain Poisson ratio of each node's first section (thickness of a
 * plane-stress sheet: lambda_3 = (A0/A)^kappa, exact for nu = 1/2).
 */
int fin_model_predict_directors(const fin_model *model, double *state);

/** Accept the last assembly's EAS parameters as the converged state. */
void fin_model_accept(fin_model *model);

/**
 * First quad element whose mid-surface at @p state (6n dofs) is folded, a
 * bow-tie or a dart (fin_geom_quad_folded), or -1 if none.  The shell is
 * integrated at its 2x2 points, which can all stay valid while a corner's
 * Jacobian has turned; the strain output refuses such a cell, so the solver
 * does not accept a state that has one.
 */
int64_t fin_model_first_folded(const fin_model *model, const double *state);

/** fin_model_first_folded, with the cut's reason written to @p reason when one is found. */
int64_t fin_model_folded_reason(const fin_model *model, const double *state, char *reason, size_t size);

/** 1 if the tangent may be unsymmetric (follower pressure or an unsymmetric hook present). */
int fin_model_unsymmetric(const fin_model *model);

/** The material callback used for fin_shell_section.material (context: fin_material). */
int fin_model_material_callback(const void *context, const double C[6], double *W, double S[6],
                                double D[36]);

#endif /* FIN_MODEL_H */
