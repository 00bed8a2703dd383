/* setup.c: the case's shell model from mesh and settings, and solver states
 * in and out of result meshes (see setup.h).
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#include "setup.h"

#include "loads.h"
#include "log.h"
#include "material.h"
#include "stats.h"
#include "strain.h"
#include "surface_io.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

int fin_setup_material(const fin_config *cfg, fin_material *m)
{
    const char *model = fin_config_string(cfg, "material", "model");
    memset(m, 0, sizeof *m);
    m->density = fin_config_real(cfg, "material", "density");
    double E = fin_config_real(cfg, "material", "youngs_modulus");
    double nu = fin_config_real(cfg, "material", "poisson_ratio");
    if (!strcmp(model, "lee-sacks") || !strcmp(model, "lee-sacks-uncoupled")) {
        m->model = !strcmp(model, "lee-sacks") ? FIN_MATERIAL_LEE_SACKS
                                                : FIN_MATERIAL_LEE_SACKS_UNCOUPLED;
        m->c0 = fin_config_real(cfg, "material", "c0");
        m->c1 = fin_config_real(cfg, "material", "c1");
        m->c2 = fin_config_real(cfg, "material", "c2");
        m->k = fin_config_real(cfg, "material", "k");
        if (m->k == 0.0)
            m->k = fin_config_real(cfg, "material", "k_over_c0") * m->c0;
    } else {
        m->model = !strcmp(model, "svk") ? FIN_MATERIAL_SVK : FIN_MATERIAL_NEO_HOOKEAN;
        m->mu = E / (2.0 * (1.0 + nu));
        m->lambda = E * nu / ((1.0 + nu) * (1.0 - 2.0 * nu));
    }
    char why[256] = "";
    if (fin_material_check(m, why, sizeof why) != 0)
        return fin_error(FIN_ERR_INPUT, "%s: [material]: %s", fin_config_path(cfg), why);
    return FIN_OK;
}

static int add_point_vectors(fin_mesh *mesh, const char *name, int components, const double *v,
                             size_t stride, size_t offset)
{
    fin_array *a = NULL;
    FIN_CALL(fin_mesh_add_point_array(mesh, name, FIN_ARRAY_REAL, components, &a));
    for (size_t i = 0; i < mesh->n_points; i++)
        for (int k = 0; k < components; k++)
            a->reals[(size_t)components * i + (size_t)k] = v[stride * i + offset + (size_t)k];
    return FIN_OK;
}

int fin_setup_check_finite(const fin_mesh *mesh)
{
    const fin_array_list *lists[2] = {&mesh->point_data, &mesh->cell_data};
    for (int l = 0; l < 2; l++)
        for (size_t i = 0; i < lists[l]->count; i++) {
            const fin_array *a = lists[l]->items[i];
            if (a->type != FIN_ARRAY_REAL)
                continue;
            for (size_t j = 0; j < a->tuples * (size_t)a->components; j++)
                if (!isfinite(a->reals[j]))
                    return fin_error(FIN_ERR_NUMERIC, "result array %s: value %zu is not finite",
                                     a->name, j);
        }
    return FIN_OK;
}

/* @p name relative to the folder of the case file (as is when absolute or
 * without a case file). */
static int relative_to_config(const fin_config *cfg, const char *name, char *path, size_t size)
{
    const char *cp = fin_config_path(cfg);
    const char *slash = cp ? strrchr(cp, '/') : NULL;
    int n;
    if (name[0] == '/' || !slash)
        n = snprintf(path, size, "%s", name);
    else
        n = snprintf(path, size, "%.*s/%s", (int)(slash - cp), cp, name);
    if (n < 0 || (size_t)n >= size)
        return fin_error(FIN_ERR_INPUT, "path too long: %s", name);
    return FIN_OK;
}

/* Contact from [contact]: per-node thickness (the section's), penalty
 * penalty_scale x E / h (fin_contact_auto_penalty, E the section material's
 * small-strain Young's modulus). */
static int setup_contact(const fin_config *cfg, fin_model *model, fin_setup_info *info)
{
    int status = FIN_OK;
    double *h = NULL, *eps = NULL;
    fin_contact *ct = NULL;
    const char *settings_name = fin_config_path(cfg)[0] ? fin_config_path(cfg) : "settings";
    for (size_t i = 0; i < model->n_sections; i++)
        if (model->sections[i].shell.node_offset != 0.0)
            return fin_error(FIN_ERR_INPUT,
                             "%s: [contact] enabled = yes needs [material] shell_nodes = mid-surface "
                             "(the contact acts on mid-surface nodes)", settings_name);
    fin_contact_settings cs;
    fin_contact_settings_default(&cs);
    cs.search_radius = fin_config_real(cfg, "contact", "search_radius");
    cs.exclude_rings = (int)fin_config_int(cfg, "contact", "exclude_rings");
    cs.exclude_factor = fin_config_real(cfg, "contact", "exclude_factor");
    /* the search costs ~1.5 ms per update on TC2 (660 nodes) serially and ~20 times more
     * with the OpenMP default on a loaded 2-core machine: serial for small models */
    cs.threads = model->threads > 0 ? model->threads : model->n_nodes < 5000 ? 1 : 0;
    double scale = fin_config_real(cfg, "contact", "penalty_scale");
    h = fin_calloc(model->n_nodes, sizeof *h);
    eps = fin_calloc(model->n_nodes, sizeof *eps);
    if (!h || !eps) {
        status = fin_error(FIN_ERR_MEMORY, "contact: out of memory");
        goto cleanup;
    }
    for (size_t e = 0; e < model->n_elements; e++) {
        const fin_model_section *sec = &model->sections[model->element_section[e]];
        double E = 0.0, nu = 0.0;
        fin_material_small_strain(&sec->material, &E, &nu);
        double t = sec->shell.thickness, p = fin_contact_auto_penalty(E, t, scale);
        for (int a = 0; a < 4; a++) {
            int64_t node = model->conn[4 * e + a];
            if (t > h[node]) {
                h[node] = t;
                eps[node] = p;
            }
        }
    }
    double hmax = 0.0;
    for (size_t a = 0; a < model->n_nodes; a++)
        hmax = fmax(hmax, h[a]);
    if (cs.search_radius <= 0.0)
        cs.search_radius = 2.0 * hmax;
    if (cs.exclude_factor > 0.0 && cs.search_radius >= cs.exclude_factor * hmax)
        fin_warning("[contact] search_radius %g mm is not below exclude_factor x thickness = %g mm: "
                    "a bent leaflet may touch its own neighbouring faces", cs.search_radius,
                    cs.exclude_factor * hmax);
    FIN_TRY(fin_contact_create(model->n_nodes, model->X, model->n_elements, model->conn, h, eps, &cs, &ct));
    info->contact = 1;
    info->contact_penalty = eps[0];
    info->contact_search_radius = cs.search_radius;
    status = fin_model_set_contact(model, ct);
    ct = NULL;
cleanup:
    fin_contact_destroy(&ct);
    fin_free(h);
    fin_free(eps);
    return status;
}

int fin_setup_contact_output(fin_mesh *out, fin_model *model, json_t **json)
{
    int status = FIN_OK;
    int64_t *seg = NULL;
    size_t n_seg = 0;
    if (json)
        *json = NULL;
    if (!model->contact)
        return FIN_OK;
    fin_array *gap = NULL, *pressure = NULL;
    double *x = fin_malloc(3 * model->n_nodes * sizeof *x);
    if (!x)
        return fin_error(FIN_ERR_MEMORY, "contact output: out of memory");
    for (size_t a = 0; a < model->n_nodes; a++)
        for (int k = 0; k < 3; k++)
            x[3 * a + (size_t)k] = model->X[3 * a + (size_t)k] + model->state[6 * a + (size_t)k];
    FIN_TRY(fin_contact_update(model->contact, x, NULL));
    FIN_TRY(fin_mesh_add_point_array(out, "contact_gap", FIN_ARRAY_REAL, 1, &gap));
    FIN_TRY(fin_mesh_add_point_array(out, "contact_pressure", FIN_ARRAY_REAL, 1, &pressure));
    fin_contact_gap_field(model->contact, gap->reals, pressure->reals);
    FIN_TRY(fin_loads_free_edge_segments(out, &seg, &n_seg));
    double coaptation = 0.0, free_edge = 0.0, hmax = 0.0;
    for (size_t i = 0; i < n_seg; i++) {
        int64_t a = seg[2 * i], b = seg[2 * i + 1];
        double l = 0.0;
        for (int k = 0; k < 3; k++) {
            double d = x[3 * a + k] - x[3 * b + k];
            l += d * d;
        }
        l = sqrt(l);
        free_edge += l;
        if (pressure->reals[a] > 0.0 && pressure->reals[b] > 0.0)
            coaptation += l;
    }
    for (size_t i = 0; i < model->n_sections; i++)
        hmax = fmax(hmax, model->sections[i].shell.thickness);
    /* the gap at the free-edge nodes (how closely the free edges meet; the search
     * radius where a node has no partner) */
    fin_stats edge_gap = {0};
    unsigned char *on_edge = fin_calloc(model->n_nodes ? model->n_nodes : 1, 1);
    if (!on_edge) {
        status = fin_error(FIN_ERR_MEMORY, "contact output: out of memory");
        goto cleanup;
    }
    for (size_t i = 0; i < 2 * n_seg; i++)
        on_edge[seg[i]] = 1;
    status = fin_stats_compute(gap->reals, model->n_nodes, on_edge, &edge_gap);
    fin_free(on_edge);
    if (status)
        goto cleanup;
    if (json) {
        fin_contact_stats st;
        fin_contact_get_stats(model->contact, &st);
        size_t in_contact = 0;
        for (size_t a = 0; a < model->n_nodes; a++)
            in_contact += pressure->reals[a] > 0.0;
        *json = json_pack("{s:f,s:f,s:f,s:f,s:f,s:I,s:I,s:I,s:I,s:f,s:I,s:I,s:f,s:f}",
                          "contact_area", st.contact_area, "coaptation_length", coaptation,
                          "free_edge_length", free_edge, "min_gap", st.min_gap,
                          "min_gap_over_thickness", hmax > 0.0 ? st.min_gap / hmax : 0.0,
                          "active_pairs", (json_int_t)st.active, "candidate_pairs",
                          (json_int_t)st.candidates, "nodes_in_contact", (json_int_t)in_contact,
                          "pattern_rebuilds", (json_int_t)model->contact_rebuilds,
                          "search_radius", st.search_radius, "updates", (json_int_t)st.updates,
                          "assemblies", (json_int_t)st.assemblies, "time_search",
                          st.seconds_search, "time_assembly", st.seconds_assembly);
        if (*json && n_seg)
            json_object_set_new(*json, "free_edge_gap", fin_stats_json(&edge_gap));
    }
cleanup:
    fin_free(x);
    fin_free(seg);
    return status;
}

int fin_setup_read_free_edge(const char *path, const fin_mesh *mesh, const char *mesh_path, double **out)
{
    int status = FIN_OK;
    fin_mesh *source = NULL;
    *out = NULL;
    FIN_TRY(fin_mesh_read(path, &source));
    fin_array *u = fin_mesh_point_array(source, "free_edge_displacement");
    if (!u)
        u = fin_mesh_point_array(source, "displacement");
    if (!u || u->type != FIN_ARRAY_REAL || u->components != 3 || source->n_points != mesh->n_points) {
        status = fin_error(FIN_ERR_INPUT,
                           "%s: expected a point array \"displacement\" (3 components) on the %zu points of %s",
                           path, mesh->n_points, mesh_path);
        goto cleanup;
    }
    for (size_t i = 0; i < 3 * mesh->n_points; i++)
        if (!isfinite(u->reals[i])) {
            status = fin_error(FIN_ERR_INPUT, "%s: displacement of point %zu is not finite", path, i / 3);
            goto cleanup;
        }
    *out = fin_malloc(3 * mesh->n_points * sizeof **out + 1);
    if (!*out) {
        status = fin_error(FIN_ERR_MEMORY, "%s: out of memory", path);
        goto cleanup;
    }
    memcpy(*out, u->reals, 3 * mesh->n_points * sizeof **out);
cleanup:
    fin_mesh_destroy(&source);
    return status;
}

/* [loads] prescribed_free_edge: the free-edge nodes (not on the annulus) follow
 * the displacement of @p path. */
static int prescribe_free_edge(const fin_config *cfg, fin_model *model, const fin_mesh *mesh,
                               const char *mesh_path, const char *path, size_t *count)
{
    int status = FIN_OK;
    double *u = NULL;
    int *fe = NULL, *an = NULL;
    size_t n_fe = 0, n_an = 0;
    *count = 0;
    if (!path)
        return fin_error(FIN_ERR_USAGE, "%s: [loads] prescribed_free_edge = yes needs --free-edge FILE "
                                        "(a mesh on the same points with a point array \"displacement\")",
                         fin_config_path(cfg)[0] ? fin_config_path(cfg) : "settings");
    FIN_TRY(fin_setup_read_free_edge(path, mesh, mesh_path, &u));
    FIN_TRY(fin_loads_tagged_nodes(mesh, "free_edge", &fe, &n_fe));
    FIN_TRY(fin_loads_tagged_nodes(mesh, "annulus", &an, &n_an));
    for (size_t a = 0; a < mesh->n_points; a++)
        if (fe[a] && !an[a]) {
            for (int k = 0; k < 3; k++)
                fin_model_fix(model, a, k, u[3 * a + k]);
            (*count)++;
        }
    if (*count == 0)
        status = fin_error(FIN_ERR_INPUT, "%s: [loads] prescribed_free_edge: no node is tagged free_edge", mesh_path);
cleanup:
    fin_free(fe);
    fin_free(an);
    fin_free(u);
    return status;
}

int fin_setup_model(const fin_config *cfg, const fin_mesh *mesh, const char *mesh_path,
                    const char *annulus_path, const char *free_edge_path, fin_model **out,
                    fin_setup_info *info)
{
    int status = FIN_OK;
    fin_model *model = NULL;
    fin_mesh *annulus = NULL;
    const char *settings_name = fin_config_path(cfg)[0] ? fin_config_path(cfg) : "settings";
    memset(info, 0, sizeof *info);
    *out = NULL;
    FIN_TRY(fin_model_create(mesh, &model));

    fin_material material;
    FIN_TRY(fin_setup_material(cfg, &material));
    int points = (int)fin_config_int(cfg, "material", "thickness_points");
    if (points != 2 && points != 3) {
        status = fin_error(FIN_ERR_INPUT,
                           "%s: [material] thickness_points = %d: the shell integrates with 2 or 3 points",
                           settings_name, points);
        goto cleanup;
    }
    const char *nodes = fin_config_string(cfg, "material", "shell_nodes");
    double offset = !strcmp(nodes, "atrial") ? 1.0 : !strcmp(nodes, "ventricular") ? -1.0 : 0.0;
    FIN_TRY(fin_model_set_section(model, 0, fin_config_real(cfg, "material", "thickness"), offset,
                                  points, &material));

    /* annulus: pinned or prescribed */
    const double *prescribed = NULL;
    if (fin_config_bool(cfg, "loads", "annulus_motion")) {
        if (!annulus_path) {
            status = fin_error(FIN_ERR_USAGE, "[loads] annulus_motion = yes needs --annulus annulus_disp.vtkhdf");
            goto cleanup;
        }
        FIN_TRY(fin_mesh_read(annulus_path, &annulus));
        /* finesse-annulus writes "annulus_displacement"; a plain "displacement" is accepted too */
        fin_array *u = fin_mesh_point_array(annulus, "annulus_displacement");
        if (!u)
            u = fin_mesh_point_array(annulus, "displacement");
        if (!u || u->type != FIN_ARRAY_REAL || u->components != 3 || annulus->n_points != mesh->n_points) {
            status = fin_error(FIN_ERR_INPUT,
                               "%s: expected a point array \"annulus_displacement\" (3 components) on the %zu points of %s",
                               annulus_path, mesh->n_points, mesh_path);
            goto cleanup;
        }
        prescribed = u->reals;
    } else if (annulus_path)
        fin_warning("--annulus given but [loads] annulus_motion = no: the annulus is pinned");
    FIN_TRY(fin_loads_constrain_tagged(model, mesh, "annulus", prescribed, &info->annulus_nodes));
    info->annulus_prescribed = prescribed != NULL;
    if (info->annulus_nodes == 0) {
        status = fin_error(FIN_ERR_INPUT, "%s: no node is tagged \"annulus\": nothing holds the leaflets",
                           mesh_path);
        goto cleanup;
    }
    if (fin_config_bool(cfg, "loads", "prescribed_free_edge"))
        FIN_TRY(prescribe_free_edge(cfg, model, mesh, mesh_path, free_edge_path, &info->free_edge_prescribed));
    else if (free_edge_path)
        fin_warning("--free-edge given but [loads] prescribed_free_edge = no: the free edge is not prescribed");
    if (fin_config_bool(cfg, "chordae", "enabled")) {
        char path[4096];
        fin_spring_law law = {fin_config_real(cfg, "chordae", "force"),
                              fin_config_real(cfg, "chordae", "stretch_slack"),
                              fin_config_real(cfg, "chordae", "stretch_taut")};
        FIN_TRY(relative_to_config(cfg, fin_config_string(cfg, "case", "chordae"), path, sizeof path));
        FIN_TRY(fin_loads_chordae(model, mesh, path, &law,
                                  (int)fin_config_int(cfg, "chordae", "insertion_branches"), &info->chordae));
    }
    double sign = !strcmp(fin_config_string(cfg, "loads", "pressure_face"), "atrial") ? -1.0 : 1.0;
    model->pressure = sign * fin_config_real(cfg, "loads", "pressure");
    info->cef_force = fin_config_real(cfg, "loads", "cef_force");
    if (info->cef_force > 0.0)
        FIN_TRY(fin_loads_cef(model, mesh, info->cef_force, info->cef_direction,
                              &info->cef_free_edge_length));
    model->threads = (int)fin_config_int(cfg, "solver", "threads");
    if (fin_config_bool(cfg, "contact", "enabled"))
        FIN_TRY(setup_contact(cfg, model, info));
    *out = model;
    model = NULL;
cleanup:
    fin_mesh_destroy(&annulus);
    fin_model_destroy(&model);
    return status;
}

void fin_setup_newton_settings(const fin_config *cfg, fin_newton_settings *s)
{
    fin_newton_settings_default(s);
    s->displacement_tolerance = fin_config_real(cfg, "solver", "displacement_tolerance");
    s->energy_tolerance = fin_config_real(cfg, "solver", "energy_tolerance");
    s->residual_tolerance = fin_config_real(cfg, "solver", "residual_tolerance");
    if (s->energy_tolerance == 0.0)
        s->energy_tolerance = INFINITY;
    if (s->residual_tolerance == 0.0)
        s->residual_tolerance = INFINITY;
    s->line_search_tolerance = fin_config_bool(cfg, "solver", "line_search")
                                   ? fin_config_real(cfg, "solver", "line_search_tolerance")
                                   : 0.0;
    s->max_iterations = (int)fin_config_int(cfg, "solver", "max_iterations");
    s->target_iterations = (int)fin_config_int(cfg, "solver", "target_iterations");
    s->initial_step = fin_config_real(cfg, "solver", "static_initial_step");
    s->min_step = fin_config_real(cfg, "solver", "static_min_step");
    s->max_step = fin_config_real(cfg, "solver", "static_max_step");
    s->max_increment = fin_config_real(cfg, "solver", "max_increment");
    if (fin_config_bool(cfg, "contact", "enabled")) {
        /* nodes must not tunnel through a leaflet in one update: cap it at h */
        double h = fin_config_real(cfg, "material", "thickness");
        if (s->max_increment == 0.0 || s->max_increment > h)
            s->max_increment = h;
        if (fin_config_bool(cfg, "contact", "augmented")) {
            s->contact_augmentations = (int)fin_config_int(cfg, "contact", "max_augmentations");
            s->contact_al_tolerance = fin_config_real(cfg, "contact", "al_tolerance");
        }
    }
    s->max_retries = (int)fin_config_int(cfg, "solver", "max_retries");
    s->max_steps = (long)fin_config_int(cfg, "solver", "max_steps");
    s->refuse_folded = fin_config_bool(cfg, "solver", "refuse_folded_quads");
    s->time_limit = fin_config_real(cfg, "solver", "time_limit");
    if (strcmp(fin_config_string(cfg, "solver", "path_following"), "arc-length") == 0) {
        s->arc_length = 1;
        s->arc_max_steps = s->max_steps;
    }
    const char *ls = fin_config_string(cfg, "solver", "linear_solver");
    s->solver = !strcmp(ls, "cholmod")   ? FIN_SOLVER_CHOLMOD
                : !strcmp(ls, "umfpack") ? FIN_SOLVER_UMFPACK
                                         : FIN_SOLVER_AUTO;
}

int fin_setup_dynamic_settings(const fin_config *cfg, fin_dynamic_settings *d)
{
    memset(d, 0, sizeof *d);
    if (strcmp(fin_config_string(cfg, "solver", "analysis"), "dynamic") != 0)
        return 0;
    d->end_time = fin_config_real(cfg, "solver", "end_time");
    d->ramp_time = fin_config_real(cfg, "loads", "ramp_time");
    d->dt_initial = fin_config_real(cfg, "solver", "dt_initial");
    d->dt_min = fin_config_real(cfg, "solver", "dt_min");
    d->dt_max = fin_config_real(cfg, "solver", "dt_max");
    d->newmark = strcmp(fin_config_string(cfg, "solver", "integrator"), "newmark") == 0;
    d->rho_inf = fin_config_real(cfg, "solver", "rho_inf");
    d->rayleigh_alpha = fin_config_real(cfg, "solver", "rayleigh_alpha");
    d->density = fin_config_real(cfg, "material", "density");
    return 1;
}

int fin_setup_write_state(fin_mesh *out, const fin_model *model)
{
    int status = FIN_OK;
    double *d = NULL, *current = NULL;
    FIN_TRY(add_point_vectors(out, "displacement", 3, model->state, 6, 0));
    d = fin_malloc(3 * model->n_nodes * sizeof *d);
    if (!d) {
        status = fin_error(FIN_ERR_MEMORY, "out of memory (output)");
        goto cleanup;
    }
    fin_array *stretch = NULL;
    FIN_TRY(fin_mesh_add_point_array(out, "thickness_stretch", FIN_ARRAY_REAL, 1, &stretch));
    for (size_t a = 0; a < model->n_nodes; a++) {
        double l = 0.0;
        for (int k = 0; k < 3; k++) {
            d[3 * a + k] = model->D[3 * a + k] + model->state[6 * a + 3 + k];
            l += d[3 * a + k] * d[3 * a + k];
        }
        stretch->reals[a] = sqrt(l);
    }
    FIN_TRY(add_point_vectors(out, "director", 3, d, 3, 0));
    FIN_TRY(add_point_vectors(out, "director_reference", 3, model->D, 3, 0));
    fin_array *alpha = NULL;
    FIN_TRY(fin_mesh_add_cell_array(out, "eas_alpha", FIN_ARRAY_REAL, 1, &alpha));
    memcpy(alpha->reals, model->alpha, model->n_elements * sizeof *alpha->reals);
    FIN_TRY(fin_mesh_current_points(out, &current));
    FIN_TRY(fin_strain_mesh(out, current));
cleanup:
    fin_free(d);
    fin_free(current);
    return status;
}

int fin_setup_read_state(fin_model *model, const fin_mesh *result, const char *path)
{
    const fin_array *u = fin_mesh_point_array(result, "displacement");
    if (!u || u->type != FIN_ARRAY_REAL || u->components != 3 || u->tuples != model->n_nodes)
        return fin_error(FIN_ERR_INPUT, "%s: expected a point array \"displacement\" (3 components) "
                         "on %zu points: is it a finesse-forward result?", path, model->n_nodes);
    const fin_array *d = fin_mesh_point_array(result, "director");
    const fin_array *alpha = fin_mesh_cell_array(result, "eas_alpha");
    for (size_t a = 0; a < model->n_nodes; a++)
        for (int k = 0; k < 3; k++) {
            model->state[6 * a + (size_t)k] = u->reals[3 * a + (size_t)k];
            if (d && d->type == FIN_ARRAY_REAL && d->components == 3)
                model->state[6 * a + 3 + (size_t)k] = d->reals[3 * a + (size_t)k] - model->D[3 * a + (size_t)k];
        }
    if (alpha && alpha->type == FIN_ARRAY_REAL && alpha->tuples == model->n_elements)
        for (size_t e = 0; e < model->n_elements; e++)
            model->alpha[e] = model->alpha_trial[e] = alpha->reals[e];
    return FIN_OK;
}

json_t *fin_setup_chordae_json(const fin_model *m)
{
    if (m->n_springs == 0)
        return NULL;
    json_t *tensions = json_array();
    double total = 0.0, lo = INFINITY, hi = 0.0, resultant[3] = {0.0, 0.0, 0.0};
    size_t taut = 0;
    for (size_t s = 0; s < m->n_springs; s++) {
        const fin_model_spring *sp = &m->springs[s];
        double xa[3], xb[3], fa[3];
        for (int k = 0; k < 3; k++) {
            xa[k] = m->X[3 * sp->node + k] + m->state[6 * sp->node + k];
            xb[k] = sp->node_b >= 0 ? m->X[3 * sp->node_b + k] + m->state[6 * sp->node_b + k] : sp->anchor[k];
        }
        fin_spring_evaluate(&sp->law, sp->rest_length, xa, xb, fa, NULL);
        double f = sqrt(fa[0] * fa[0] + fa[1] * fa[1] + fa[2] * fa[2]);
        json_array_append_new(tensions, json_real(f));
        total += f;
        for (int k = 0; k < 3; k++)
            resultant[k] += fa[k];
        if (f > 0.0) {
            taut++;
            lo = fmin(lo, f);
            hi = fmax(hi, f);
        }
    }
    return json_pack("{s:I,s:I,s:f,s:f,s:f,s:[f,f,f],s:o}", "springs", (json_int_t)m->n_springs, "taut",
                     (json_int_t)taut, "total", total, "min", taut ? lo : 0.0, "max", hi, "resultant",
                     resultant[0], resultant[1], resultant[2], "tensions", tensions);
}

json_t *fin_setup_history_json(const fin_newton_result *result)
{
    json_t *steps = json_array();
    for (size_t i = 0; i < result->n_steps; i++) {
        const fin_step_record *r = &result->steps[i];
        json_array_append_new(steps, json_pack("{s:f,s:f,s:i,s:i,s:f,s:f,s:f,s:f}", "time", r->time,
                                               "dt", r->dt, "iterations", r->iterations, "cuts",
                                               r->cuts, "residual", r->residual, "energy",
                                               r->energy, "displacement", r->displacement,
                                               "wall_time", r->seconds));
        if (r->kinetic_energy > 0.0 || r->stored_energy > 0.0) { /* dynamic */
            json_t *last = json_array_get(steps, json_array_size(steps) - 1);
            json_object_set_new(last, "stored_energy", json_real(r->stored_energy));
            json_object_set_new(last, "kinetic_energy", json_real(r->kinetic_energy));
            json_object_set_new(last, "external_work", json_real(r->external_work));
            json_object_set_new(last, "damping_work", json_real(r->damping_work));
            json_object_set_new(last, "numerical_dissipation", json_real(r->numerical_dissipation));
            json_object_set_new(last, "augmentation_work", json_real(r->augmentation_work));
        }
    }
    return steps;
}

json_t *fin_setup_totals_json(const fin_newton_result *result, const fin_model *model)
{
    json_t *totals = json_object();
    json_object_set_new(totals, "solve_wall_time", json_real(result->seconds_total));
    json_object_set_new(totals, "steps", json_integer((json_int_t)result->n_steps));
    json_object_set_new(totals, "iterations", json_integer(result->total_iterations));
    json_object_set_new(totals, "failed_attempts", json_integer(result->failed_attempts));
    json_object_set_new(totals, "predictor_fallbacks", json_integer(result->predictor_fallbacks));
    json_object_set_new(totals, "assemblies", json_integer(result->assemblies));
    json_object_set_new(totals, "factorizations", json_integer(result->solver.factorizations));
    json_object_set_new(totals, "symbolic_analyses", json_integer(result->solver.symbolic_analyses));
    json_object_set_new(totals, "time_assembly", json_real(result->seconds_assembly));
    json_object_set_new(totals, "time_factorization",
                        json_real(result->solver.seconds_factor + result->solver.seconds_symbolic));
    json_object_set_new(totals, "time_solve", json_real(result->solver.seconds_solve));
    json_object_set_new(totals, "linear_solver",
                        json_string(result->solver.last_method ? result->solver.last_method : ""));
    json_object_set_new(totals, "equations", json_integer((json_int_t)model->n_eq));
    const fin_step_record *last = result->n_steps ? &result->steps[result->n_steps - 1] : NULL;
    if (last && (last->kinetic_energy > 0.0 || last->stored_energy > 0.0 || last->external_work != 0.0)) {
        /* dynamic: the energy balance (dynamics.h); the work of prescribed motion
         * (reactions at moving constrained dofs) is not in it */
        int moving = 0;
        double created = 0.0;
        for (size_t i = 0; i < 6 * model->n_nodes; i++)
            if (model->eq[i] < 0 && model->prescribed[i] != 0.0)
                moving = 1;
        for (size_t i = 0; i < result->n_steps; i++)
            created = fmin(created, result->steps[i].numerical_dissipation);
        double initial = last->kinetic_energy + last->stored_energy + last->damping_work +
                         last->numerical_dissipation - last->external_work - last->augmentation_work;
        double scale = fmax(fabs(last->external_work), fabs(initial));
        json_t *b = json_object();
        json_object_set_new(b, "initial_energy", json_real(initial));
        json_object_set_new(b, "external_work", json_real(last->external_work));
        json_object_set_new(b, "kinetic_energy", json_real(last->kinetic_energy));
        json_object_set_new(b, "stored_energy", json_real(last->stored_energy));
        json_object_set_new(b, "damping_work", json_real(last->damping_work));
        json_object_set_new(b, "augmentation_work", json_real(last->augmentation_work));
        json_object_set_new(b, "numerical_dissipation", json_real(last->numerical_dissipation));
        json_object_set_new(b, "numerical_dissipation_min", json_real(created));
        json_object_set_new(b, "relative_numerical_dissipation",
                            json_real(scale > 0.0 ? last->numerical_dissipation / scale : 0.0));
        json_object_set_new(b, "relative_energy_created", json_real(scale > 0.0 ? -created / scale : 0.0));
        json_object_set_new(b, "prescribed_motion", json_boolean(moving));
        json_object_set_new(totals, "energy_balance", b);
    }
    if (model->contact) {
        fin_contact_stats st;
        fin_contact_get_stats(model->contact, &st);
        json_object_set_new(totals, "time_contact_search", json_real(st.seconds_search));
        json_object_set_new(totals, "time_contact_assembly", json_real(st.seconds_assembly));
        json_object_set_new(totals, "contact_share_of_solve",
                            json_real(result->seconds_total > 0.0
                                          ? (st.seconds_search + st.seconds_assembly) / result->seconds_total
                                          : 0.0));
        json_object_set_new(totals, "contact_augmentations", json_integer(result->contact_augmentations));
        json_object_set_new(totals, "contact_unsettled", json_integer(result->contact_unsettled));
        json_object_set_new(totals, "contact_freezes", json_integer(result->contact_freezes));
        json_object_set_new(totals, "contact_pattern_rebuilds", json_integer(model->contact_rebuilds));
    }
    return totals;
}
