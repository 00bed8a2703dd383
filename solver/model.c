/* model.c: the discrete shell model and its assembly.
 *
 * Reference directors: D_a = normalized sum over the cells around node a of
 * the cell-centre normal x,xi x x,eta (|.| = a quarter of the cell area for
 * a parallelogram), i.e. the area-weighted average normal in the mesh's own
 * orientation (FE normals point to the atrium).
 * Assembly: elements in parallel (OpenMP), each evaluating the shell
 * (shell.c) and, when loaded, the follower pressure on its nodal surface
 * (pressure.c); blocks go into the fixed CSC pattern with atomic adds.  The
 * pressure stiffness enters with a minus sign (R = f_int - f_ext).  Nodal
 * forces and springs are added serially (few entries), then the hooks
 * (enforcement, contact) in the order they were added.
 * Contact (contact.h, only when model->contact is set): FIRST the search at
 * x = X + u (fin_contact_update); when a tangent is wanted and an active pair
 * lies outside the pattern, the pattern is rebuilt from the element, spring
 * and current contact candidate blocks (a new fin_sparse: sparse.c
 * recognises the new pattern by its hash and analyses it again); after the
 * springs, the contact residual, energy and tangent blocks (serial).
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#include "model.h"

#include "geom.h"
#include "log.h"
#include "pressure.h"

#include <math.h>
#include <stdio.h>
#include <omp.h>
#include <string.h>

int fin_model_material_callback(const void *context, const double C[6], double *W, double S[6],
                                double D[36])
{
    /* Out-of-range states are normal during line searches: refuse them here,
     * quietly, instead of letting the material report an error message. */
    const fin_material *m = context;
    double det = C[0] * (C[1] * C[2] - C[4] * C[4]) - C[3] * (C[3] * C[2] - C[4] * C[5]) +
                 C[5] * (C[3] * C[4] - C[1] * C[5]);
    if (!(det > 0.0))
        return FIN_ERR_NUMERIC;
    if (m->model == FIN_MATERIAL_LEE_SACKS || m->model == FIN_MATERIAL_LEE_SACKS_UNCOUPLED) {
        double I1 = C[0] + C[1] + C[2];
        if (m->model == FIN_MATERIAL_LEE_SACKS_UNCOUPLED)
            I1 *= pow(det, -1.0 / 3.0);
        if (!(m->c2 * (I1 - 3.0) * (I1 - 3.0) <= 0.999 * FIN_MATERIAL_EXP_LIMIT))
            return FIN_ERR_NUMERIC;
    }
    return fin_material_evaluate(context, C, W, S, D);
}

int fin_model_create(const fin_mesh *mesh, fin_model **out)
{
    int status = FIN_OK;
    fin_model *m = NULL;
    *out = NULL;
    if (mesh->n_cells == 0 || mesh->n_points == 0)
        return fin_error(FIN_ERR_INPUT, "model: the mesh has no cells");
    m = fin_calloc(1, sizeof *m);
    if (!m)
        return fin_error(FIN_ERR_MEMORY, "model: out of memory");
    size_t n = mesh->n_points, ne = mesh->n_cells;
    m->n_nodes = n;
    m->n_elements = ne;
    m->X = fin_malloc(3 * n * sizeof *m->X);
    m->D = fin_calloc(3 * n, sizeof *m->D);
    m->conn = fin_malloc(4 * ne * sizeof *m->conn);
    m->element_section = fin_calloc(ne, sizeof *m->element_section);
    m->alpha = fin_calloc(ne, sizeof *m->alpha);
    m->alpha_trial = fin_calloc(ne, sizeof *m->alpha_trial);
    m->state = fin_calloc(6 * n, sizeof *m->state);
    m->eq = fin_calloc(6 * n, sizeof *m->eq);
    m->prescribed = fin_calloc(6 * n, sizeof *m->prescribed);
    if (!m->X || !m->D || !m->conn || !m->element_section || !m->alpha || !m->alpha_trial ||
        !m->state || !m->eq || !m->prescribed) {
        status = fin_error(FIN_ERR_MEMORY, "model: out of memory (%zu nodes)", n);
        goto cleanup;
    }
    memcpy(m->X, mesh->points, 3 * n * sizeof *m->X);
    for (size_t e = 0; e < ne; e++) {
        size_t size = fin_mesh_cell_size(mesh, e);
        const int64_t *ids = fin_mesh_cell_points(mesh, e);
        if (size == 4)
            memcpy(m->conn + 4 * e, ids, 4 * sizeof *ids);
        else if (size == 3) {
            memcpy(m->conn + 4 * e, ids, 3 * sizeof *ids);
            m->conn[4 * e + 3] = ids[2];
        } else {
            status = fin_error(FIN_ERR_INPUT, "model: cell %zu has %zu points (3 or 4 expected)",
                               e, size);
            goto cleanup;
        }
        const int64_t *c = m->conn + 4 * e;
        double a1[3], a2[3], nrm[3];
        for (int k = 0; k < 3; k++) {
            const double *x0 = m->X + 3 * c[0], *x1 = m->X + 3 * c[1], *x2 = m->X + 3 * c[2],
                         *x3 = m->X + 3 * c[3];
            a1[k] = 0.25 * (-x0[k] + x1[k] + x2[k] - x3[k]);
            a2[k] = 0.25 * (-x0[k] - x1[k] + x2[k] + x3[k]);
        }
        nrm[0] = a1[1] * a2[2] - a1[2] * a2[1];
        nrm[1] = a1[2] * a2[0] - a1[0] * a2[2];
        nrm[2] = a1[0] * a2[1] - a1[1] * a2[0];
        for (int a = 0; a < 4; a++) {
            if (a == 3 && c[3] == c[2])
                break;
            for (int k = 0; k < 3; k++)
                m->D[3 * c[a] + k] += nrm[k];
        }
    }
    for (size_t a = 0; a < n; a++) {
        double *d = m->D + 3 * a, len = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        if (!(len > 0.0)) {
            status = fin_error(FIN_ERR_INPUT,
                               "model: node %zu has no cell with a non-degenerate normal", a);
            goto cleanup;
        }
        for (int k = 0; k < 3; k++)
            d[k] /= len;
    }
    *out = m;
    m = NULL;
cleanup:
    fin_model_destroy(&m);
    return status;
}

void fin_model_destroy(fin_model **model)
{
    if (!model || !*model)
        return;
    fin_model *m = *model;
    fin_free(m->X);
    fin_free(m->D);
    fin_free(m->conn);
    fin_free(m->element_section);
    fin_free(m->sections);
    fin_free(m->alpha);
    fin_free(m->alpha_trial);
    fin_free(m->state);
    fin_free(m->eq);
    fin_free(m->prescribed);
    fin_free(m->pressure_on);
    fin_free(m->force);
    fin_free(m->springs);
    fin_free(m->external_force);
    fin_free(m->hook_scratch);
    fin_contact_destroy(&m->contact);
    fin_free(m->contact_x);
    fin_sparse_destroy(&m->K);
    fin_free(m);
    *model = NULL;
}

int fin_model_set_section(fin_model *model, size_t index, double thickness, double node_offset,
                          int thickness_points, const fin_material *material)
{
    if (index >= model->n_sections) {
        fin_model_section *grown =
            fin_realloc_array(model->sections, index + 1, sizeof *model->sections);
        if (!grown)
            return fin_error(FIN_ERR_MEMORY, "model: out of memory (sections)");
        memset(grown + model->n_sections, 0,
               (index + 1 - model->n_sections) * sizeof *grown);
        model->sections = grown;
        model->n_sections = index + 1;
    }
    if (!(thickness > 0.0) || !isfinite(thickness))
        return fin_error(FIN_ERR_INPUT, "model: section %zu: thickness %g mm is not positive",
                         index, thickness);
    fin_model_section *s = &model->sections[index];
    s->material = *material;
    s->shell.thickness = thickness;
    s->shell.node_offset = node_offset;
    s->shell.thickness_points = thickness_points;
    s->shell.material = fin_model_material_callback;
    for (size_t i = 0; i < model->n_sections; i++)
        model->sections[i].shell.material_context = &model->sections[i].material;
    return FIN_OK;
}

void fin_model_fix(fin_model *model, size_t node, int dof, double value)
{
    model->eq[6 * node + (size_t)dof] = -1;
    model->prescribed[6 * node + (size_t)dof] = value;
}

int fin_model_add_spring(fin_model *model, const fin_model_spring *spring)
{
    fin_model_spring *grown =
        fin_realloc_array(model->springs, model->n_springs + 1, sizeof *model->springs);
    if (!grown)
        return fin_error(FIN_ERR_MEMORY, "model: out of memory (springs)");
    model->springs = grown;
    model->springs[model->n_springs++] = *spring;
    return FIN_OK;
}

/* Element equation numbers in element dof order (u_1..u_4, w_1..w_4). */
static void element_equations(const fin_model *m, size_t e, int64_t eq[24])
{
    for (int s = 0; s < 8; s++)
        for (int k = 0; k < 3; k++) {
            int64_t node = m->conn[4 * e + s % 4];
            eq[3 * s + k] = m->eq[6 * node + (s < 4 ? k : 3 + k)];
        }
}

/* Build the tangent pattern: element, spring and (with contact) the blocks
 * of the contact candidates of the last search; then mark them. */
static int build_pattern(fin_model *model)
{
    int status = FIN_OK;
    int64_t *offsets = NULL, *eqs = NULL, *c_offsets = NULL, *c_eqs = NULL;
    size_t nc = 0, nc_eqs = 0;
    if (model->contact) {
        FIN_TRY(fin_contact_pattern_blocks(model->contact, model->eq, &nc, &c_offsets, &c_eqs));
        nc_eqs = nc ? (size_t)c_offsets[nc] : 0;
    }
    size_t nb = model->n_elements + model->n_springs + nc;
    offsets = fin_malloc((nb + 1) * sizeof *offsets);
    eqs = fin_malloc((24 * model->n_elements + 6 * model->n_springs + nc_eqs + 1) * sizeof *eqs);
    if (!offsets || !eqs) {
        status = fin_error(FIN_ERR_MEMORY, "model: out of memory (pattern)");
        goto cleanup;
    }
    size_t p = 0;
    offsets[0] = 0;
    for (size_t e = 0; e < model->n_elements; e++) {
        element_equations(model, e, eqs + p);
        p += 24;
        offsets[e + 1] = (int64_t)p;
    }
    for (size_t s = 0; s < model->n_springs; s++) {
        const fin_model_spring *sp = &model->springs[s];
        for (int k = 0; k < 3; k++)
            eqs[p++] = model->eq[6 * sp->node + k];
        if (sp->node_b >= 0)
            for (int k = 0; k < 3; k++)
                eqs[p++] = model->eq[6 * sp->node_b + k];
        offsets[model->n_elements + s + 1] = (int64_t)p;
    }
    for (size_t b = 0; b < nc; b++) {
        for (int64_t i = c_offsets[b]; i < c_offsets[b + 1]; i++)
            eqs[p++] = c_eqs[i];
        offsets[model->n_elements + model->n_springs + b + 1] = (int64_t)p;
    }
    fin_sparse_destroy(&model->K);
    FIN_TRY(fin_sparse_create(model->n_eq, nb, offsets, eqs, &model->K));
    if (model->contact)
        FIN_TRY(fin_contact_pattern_mark(model->contact));
cleanup:
    fin_free(offsets);
    fin_free(eqs);
    fin_free(c_offsets);
    fin_free(c_eqs);
    return status;
}

int fin_model_set_contact(fin_model *model, fin_contact *contact)
{
    fin_contact_destroy(&model->contact);
    fin_free(model->contact_x);
    model->contact_x = NULL;
    model->contact = contact;
    if (!contact)
        return FIN_OK;
    model->contact_x = fin_malloc(3 * model->n_nodes * sizeof *model->contact_x);
    if (!model->contact_x) {
        fin_contact_destroy(&model->contact);
        return fin_error(FIN_ERR_MEMORY, "model: out of memory (contact)");
    }
    return FIN_OK;
}

int fin_model_accept_contact(fin_model *model)
{
    return model->contact ? fin_contact_accept(model->contact) : FIN_OK;
}

/* The contact search at state q. */
static int contact_update(fin_model *m, const double *state)
{
    for (size_t a = 0; a < m->n_nodes; a++)
        for (int k = 0; k < 3; k++)
            m->contact_x[3 * a + (size_t)k] = m->X[3 * a + (size_t)k] + state[6 * a + (size_t)k];
    return fin_contact_update(m->contact, m->contact_x, NULL);
}

int fin_model_update_contact(fin_model *model, const double *state)
{
    return model->contact ? contact_update(model, state) : FIN_OK;
}

int fin_model_finalize(fin_model *model)
{
    size_t n = 0;
    for (size_t i = 0; i < 6 * model->n_nodes; i++)
        if (model->eq[i] >= 0)
            model->eq[i] = (int64_t)n++;
    model->n_eq = n;
    if (n == 0)
        return fin_error(FIN_ERR_INPUT, "model: every dof is constrained");
    if (model->n_sections == 0)
        return fin_error(FIN_ERR_INTERNAL, "model: no section set");
    for (size_t e = 0; e < model->n_elements; e++)
        if ((size_t)model->element_section[e] >= model->n_sections)
            return fin_error(FIN_ERR_INPUT, "model: element %zu: section %d not set", e,
                             model->element_section[e]);
    if (model->contact) {
        for (size_t i = 0; i < model->n_sections; i++)
            if (model->sections[i].shell.node_offset != 0.0)
                return fin_error(FIN_ERR_INPUT,
                                 "model: contact needs the nodes on the mid-surface (section %zu "
                                 "has its nodes on a face)", i);
        FIN_CALL(contact_update(model, model->state));
    }
    return build_pattern(model);
}

void fin_model_apply_constraints(const fin_model *model, double *state, double lambda)
{
    if (model->hold_loads)
        lambda = 1.0;
    for (size_t i = 0; i < 6 * model->n_nodes; i++)
        if (model->eq[i] < 0)
            state[i] = lambda * model->prescribed[i];
}

int fin_model_unsymmetric(const fin_model *model)
{
    int u = model->pressure != 0.0;
    for (size_t i = 0; i < model->n_hooks; i++)
        u |= model->hooks[i].unsymmetric != 0;
    return u;
}

int fin_model_add_hook(fin_model *model, fin_model_hook_fn assemble, void *context, int unsymmetric)
{
    if (model->n_hooks == FIN_MODEL_MAX_HOOKS)
        return fin_error(FIN_ERR_INTERNAL, "model: more than %d assembly hooks", FIN_MODEL_MAX_HOOKS);
    model->hooks[model->n_hooks++] = (fin_model_hook){assemble, context, unsymmetric, NULL, NULL};
    return FIN_OK;
}

void fin_model_set_hook_pairing(fin_model *model, fin_model_hook_switches_fn switches,
                                fin_model_hook_freeze_fn freeze)
{
    if (model->n_hooks == 0)
        return;
    model->hooks[model->n_hooks - 1].switches = switches;
    model->hooks[model->n_hooks - 1].freeze = freeze;
}

long fin_model_pairing_switches(const fin_model *model)
{
    long n = 0;
    if (model->contact) {
        fin_contact_stats st;
        fin_contact_get_stats(model->contact, &st);
        n += (long)st.face_switches;
    }
    for (size_t k = 0; k < model->n_hooks; k++)
        if (model->hooks[k].switches)
            n += model->hooks[k].switches(model->hooks[k].context);
    return n;
}

void fin_model_freeze_pairing(fin_model *model, int on)
{
    fin_contact_freeze_faces(model->contact, on);
    for (size_t k = 0; k < model->n_hooks; k++)
        if (model->hooks[k].freeze)
            model->hooks[k].freeze(model->hooks[k].context, on);
}

int fin_model_track_external_force(fin_model *model)
{
    if (model->external_force)
        return FIN_OK;
    model->external_force = fin_calloc(model->n_eq + 1, sizeof *model->external_force);
    model->hook_scratch = fin_calloc(model->n_eq + 1, sizeof *model->hook_scratch);
    if (!model->external_force || !model->hook_scratch)
        return fin_error(FIN_ERR_MEMORY, "model: out of memory for the work bookkeeping (%zu equations)",
                         model->n_eq);
    return FIN_OK;
}

int fin_model_assemble(fin_model *model, const double *state, double lambda, double *R,
                       int tangent, double *energy, fin_assembly_info *info)
{
    fin_model *m = model;
    const double time = lambda; /* pseudo-time, passed to the hooks */
    if (m->hold_loads)
        lambda = 1.0;
    double t0 = omp_get_wtime(), total_energy = 0.0, force_scale = 0.0;
    int64_t failed = -1, worst = -1;
    double worst_ratio = INFINITY;
    int status = FIN_OK;
    if (m->contact) {
        status = contact_update(m, state);
        if (status == FIN_OK && tangent && fin_contact_pattern_changed(m->contact)) {
            status = build_pattern(m);
            m->contact_rebuilds++;
        }
        if (status != FIN_OK) {
            if (info) {
                info->failed_element = -1;
                info->worst_element = -1;
                info->min_jacobian_ratio = INFINITY;
                info->force_scale = 0.0;
            }
            return status;
        }
    }
    double *fx = R ? m->external_force : NULL; /* the work bookkeeping's forces */
    if (R)
        memset(R, 0, m->n_eq * sizeof *R);
    if (fx)
        memset(fx, 0, m->n_eq * sizeof *fx);
    if (tangent)
        fin_sparse_zero(m->K);
    /* auto: one thread for small models, where the fork/join and the spinning
     * of idle threads cost more than the elements */
    int threads = m->threads > 0 ? m->threads : m->n_elements < 1000 ? 1 : omp_get_max_threads();
#pragma omp parallel num_threads(threads)
    {
        double local_ratio = INFINITY, local_energy = 0.0, local_scale = 0.0;
        int64_t local_worst = -1, local_failed = -1;
        int local_status = FIN_OK;
#pragma omp for schedule(dynamic, 64)
        for (size_t e = 0; e < m->n_elements; e++) {
            double Xe[12], De[12], qe[24], fe[24], Ke[576], Pe = 0.0;
            int64_t eq[24];
            fin_shell_info si;
            const int64_t *c = m->conn + 4 * e;
            const fin_shell_section *sec = &m->sections[m->element_section[e]].shell;
            if (local_failed >= 0)
                continue;
            for (int a = 0; a < 4; a++)
                for (int k = 0; k < 3; k++) {
                    Xe[3 * a + k] = m->X[3 * c[a] + k];
                    De[3 * a + k] = m->D[3 * c[a] + k];
                    qe[3 * a + k] = state[6 * c[a] + k];
                    qe[12 + 3 * a + k] = state[6 * c[a] + 3 + k];
                }
            double alpha = m->alpha[e];
            int st = fin_shell_quad_evaluate(sec, Xe, De, qe, &alpha, &Pe, R ? fe : NULL,
                                             tangent ? Ke : NULL, &si);
            if (st != FIN_OK) {
                local_failed = (int64_t)e;
                local_status = st;
                continue;
            }
            m->alpha_trial[e] = alpha;
            local_energy += Pe;
            if (R)
                for (int i = 0; i < 24; i++)
                    local_scale += fe[i] * fe[i];
            if (si.min_jacobian_ratio < local_ratio) {
                local_ratio = si.min_jacobian_ratio;
                local_worst = (int64_t)e;
            }
            element_equations(m, e, eq);
            if (m->pressure != 0.0 && (!m->pressure_on || m->pressure_on[e])) {
                double xe[12], fp[12], Kp[144];
                for (int i = 0; i < 12; i++)
                    xe[i] = Xe[i] + qe[i];
                fin_pressure_quad(xe, lambda * m->pressure, fp, tangent ? Kp : NULL);
                if (R)
                    for (int i = 0; i < 12; i++)
                        fe[i] -= fp[i];
                if (fx)
                    for (int i = 0; i < 12; i++)
                        if (eq[i] >= 0) {
#pragma omp atomic
                            fx[eq[i]] += fp[i];
                        }
                if (tangent)
                    for (int i = 0; i < 12; i++)
                        for (int j = 0; j < 12; j++)
                            Ke[24 * i + j] -= Kp[12 * i + j];
            }
            if (R)
                for (int i = 0; i < 24; i++)
                    if (eq[i] >= 0) {
#pragma omp atomic
                        R[eq[i]] += fe[i];
                    }
            if (tangent) {
                /* atomic adds only when threads share K: a locked add per entry costs
                 * ~10 % of a one-thread assembly (576 per element) */
                int st2 = threads > 1 ? fin_sparse_add_atomic(m->K, 24, eq, Ke) : fin_sparse_add(m->K, 24, eq, Ke);
                if (st2 != FIN_OK) {
                    local_failed = (int64_t)e;
                    local_status = st2;
                }
            }
        }
#pragma omp critical(fin_model_assemble)
        {
            total_energy += local_energy;
            force_scale += local_scale;
            if (local_ratio < worst_ratio) {
                worst_ratio = local_ratio;
                worst = local_worst;
            }
            if (local_failed >= 0 && (failed < 0 || local_failed < failed)) {
                failed = local_failed;
                status = local_status;
            }
        }
    }
    if (status == FIN_OK) {
        if (m->force && R)
            for (size_t i = 0; i < 6 * m->n_nodes; i++)
                if (m->eq[i] >= 0) {
                    R[m->eq[i]] -= lambda * m->force[i];
                    if (fx)
                        fx[m->eq[i]] += lambda * m->force[i];
                }
        for (size_t s = 0; s < m->n_springs && status == FIN_OK; s++) {
            const fin_model_spring *sp = &m->springs[s];
            double xa[3], xb[3], fa[3], Ks[9], Kb[36];
            int64_t eq[6];
            int nb = sp->node_b >= 0 ? 6 : 3;
            for (int k = 0; k < 3; k++) {
                xa[k] = m->X[3 * sp->node + k] + state[6 * sp->node + k];
                xb[k] = sp->node_b >= 0 ? m->X[3 * sp->node_b + k] + state[6 * sp->node_b + k]
                                        : sp->anchor[k];
                eq[k] = m->eq[6 * sp->node + k];
                if (nb == 6)
                    eq[3 + k] = m->eq[6 * sp->node_b + k];
            }
            fin_spring_evaluate(&sp->law, sp->rest_length, xa, xb, fa, Ks);
            double d2 = 0.0;
            for (int k = 0; k < 3; k++)
                d2 += (xb[k] - xa[k]) * (xb[k] - xa[k]);
            total_energy += sp->rest_length * fin_spring_law_energy(&sp->law, sqrt(d2) / sp->rest_length);
            if (R)
                for (int k = 0; k < 3; k++) {
                    if (eq[k] >= 0)
                        R[eq[k]] -= fa[k];
                    if (nb == 6 && eq[3 + k] >= 0)
                        R[eq[3 + k]] += fa[k];
                }
            if (tangent) {
                for (int i = 0; i < 3; i++)
                    for (int j = 0; j < 3; j++) {
                        double v = Ks[3 * i + j];
                        Kb[nb * i + j] = -v;
                        if (nb == 6) {
                            Kb[nb * i + 3 + j] = v;
                            Kb[nb * (3 + i) + j] = v;
                            Kb[nb * (3 + i) + 3 + j] = -v;
                        }
                    }
                status = fin_sparse_add(m->K, (size_t)nb, eq, Kb);
            }
        }
    }
    if (status == FIN_OK && m->contact) {
        double ec = 0.0;
        status = fin_contact_add_to_system(m->contact, m->eq, R, tangent ? m->K : NULL, &ec);
        m->contact_energy = ec;
        total_energy += ec;
    }
    if (fx && m->n_hooks > 0)
        memcpy(m->hook_scratch, R, m->n_eq * sizeof *R);
    for (size_t h = 0; h < m->n_hooks && status == FIN_OK; h++)
        status = m->hooks[h].assemble(m->hooks[h].context, m, state, time, R, tangent);
    if (fx && m->n_hooks > 0) /* a hook's residual is minus its force */
        for (size_t i = 0; i < m->n_eq; i++)
            fx[i] -= R[i] - m->hook_scratch[i];
    if (energy)
        *energy = total_energy;
    if (info) {
        info->failed_element = failed;
        info->worst_element = worst;
        info->min_jacobian_ratio = worst_ratio;
        info->force_scale = sqrt(force_scale);
    }
    m->assemblies++;
    m->seconds_assembly += omp_get_wtime() - t0;
    return status;
}

void fin_model_accept(fin_model *model)
{
    memcpy(model->alpha, model->alpha_trial, model->n_elements * sizeof *model->alpha);
}

int64_t fin_model_first_folded(const fin_model *model, const double *state)
{
    for (size_t e = 0; e < model->n_elements; e++) {
        const int64_t *nodes = model->conn + 4 * e;
        if (nodes[3] == nodes[2])
            continue; /* a triangle cannot fold */
        double x[4][3];
        for (int k = 0; k < 4; k++)
            for (int d = 0; d < 3; d++)
                x[k][d] = model->X[3 * nodes[k] + d] + state[6 * nodes[k] + d];
        if (fin_geom_quad_folded(x[0], x[1], x[2], x[3]))
            return (int64_t)e;
    }
    return -1;
}

int64_t fin_model_folded_reason(const fin_model *model, const double *state, char *reason, size_t size)
{
    int64_t folded = fin_model_first_folded(model, state);
    if (folded >= 0)
        snprintf(reason, size, "element %lld is folded at the converged state (a corner's Jacobian opposes "
                               "the centre's)", (long long)folded);
    return folded;
}

int fin_model_predict_directors(const fin_model *model, double *state)
{
    const fin_model *m = model;
    size_t n = m->n_nodes;
    double *acc = fin_calloc(5 * n, sizeof *acc); /* normal (3), area, reference area */
    double *kappa = fin_calloc(n, sizeof *kappa);
    if (!acc || !kappa) {
        fin_free(acc);
        fin_free(kappa);
        return fin_error(FIN_ERR_MEMORY, "model: out of memory (director predictor)");
    }
    for (size_t e = 0; e < m->n_elements; e++) {
        const int64_t *c = m->conn + 4 * e;
        double a1[3], a2[3], A1[3], A2[3], nrm[3], N0[3];
        for (int k = 0; k < 3; k++) {
            double x[4], X[4];
            for (int a = 0; a < 4; a++) {
                X[a] = m->X[3 * c[a] + k];
                x[a] = X[a] + state[6 * c[a] + k];
            }
            a1[k] = 0.25 * (-x[0] + x[1] + x[2] - x[3]);
            a2[k] = 0.25 * (-x[0] - x[1] + x[2] + x[3]);
            A1[k] = 0.25 * (-X[0] + X[1] + X[2] - X[3]);
            A2[k] = 0.25 * (-X[0] - X[1] + X[2] + X[3]);
        }
        nrm[0] = a1[1] * a2[2] - a1[2] * a2[1];
        nrm[1] = a1[2] * a2[0] - a1[0] * a2[2];
        nrm[2] = a1[0] * a2[1] - a1[1] * a2[0];
        N0[0] = A1[1] * A2[2] - A1[2] * A2[1];
        N0[1] = A1[2] * A2[0] - A1[0] * A2[2];
        N0[2] = A1[0] * A2[1] - A1[1] * A2[0];
        double area = sqrt(nrm[0] * nrm[0] + nrm[1] * nrm[1] + nrm[2] * nrm[2]);
        double area0 = sqrt(N0[0] * N0[0] + N0[1] * N0[1] + N0[2] * N0[2]);
        double youngs, nu;
        fin_material_small_strain(&m->sections[m->element_section[e]].material, &youngs, &nu);
        for (int a = 0; a < 4; a++) {
            if (a == 3 && c[3] == c[2])
                break;
            double *p = acc + 5 * c[a];
            for (int k = 0; k < 3; k++)
                p[k] += nrm[k];
            p[3] += area;
            p[4] += area0;
            kappa[c[a]] = nu / (1.0 - nu);
        }
    }
    for (size_t a = 0; a < n; a++) {
        double *p = acc + 5 * a, len = sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
        if (!(len > 0.0) || !(p[3] > 0.0))
            continue;
        double s = pow(p[4] / p[3], kappa[a]);
        for (int k = 0; k < 3; k++)
            if (m->eq[6 * a + 3 + k] >= 0)
                state[6 * a + 3 + k] = s * p[k] / len - m->D[3 * a + k];
    }
    fin_free(acc);
    fin_free(kappa);
    return FIN_OK;
}
