/* forward.c: finesse-forward, the forward FE simulation of valve closure.
 *
 *   finesse-forward MESH.vtkhdf -c CASE.ini -o forward.vtkhdf
 *                   [--annulus annulus_disp.vtkhdf] [--set section.key=value ...]
 *
 * Reads the leaflet mesh (point tags "annulus", "free_edge"), builds the
 * shell model (shell.c, material per [material]), pins the annulus nodes or
 * prescribes their displacement from --annulus (point array "displacement",
 * ramped), applies the follower pressure ([loads] pressure on the pressure
 * face: "ventricular" pushes toward the atrium, along the FE normal) and the
 * CEF (loads.c), and solves statically with Newton and adaptive load steps
 * (newton.c).  The output is the input mesh with point arrays
 * "displacement" (mm), "director" (current director d, for continuation),
 * "director_reference" (D), "thickness_stretch" (|d|/|D|), cell array
 * "eas_alpha" (EAS state), the strains of core/strain.h ("E1", "E2", ...)
 * and metadata "forward": settings, per-step convergence history and totals.
 * Written atomically; nothing is written when the solve fails (exit 1) or a
 * value is not finite.
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#include "config.h"
#include "loads.h"
#include "log.h"
#include "material.h"
#include "mesh.h"
#include "model.h"
#include "newton.h"
#include "strain.h"
#include "surface_io.h"

#include <math.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define MAX_SETS 64

typedef struct forward_ctrl {
    const char *mesh_path;
    const char *config_path;
    const char *output_path;
    const char *annulus_path;
    const char *sets[MAX_SETS];
    int n_sets;
    int verbosity;
} forward_ctrl;

static void usage(FILE *stream)
{
    fprintf(stream,
            "usage: finesse-forward MESH.vtkhdf -c CASE.ini -o forward.vtkhdf\n"
            "                       [--annulus annulus_disp.vtkhdf] [--set section.key=value ...]\n"
            "                       [-v] [-q] [-h]\n"
            "Forward shell simulation of valve closure (pressure, pinned or moving annulus, CEF).\n"
            "  -c, --config FILE    case settings ([material], [loads], [solver]); default: defaults\n"
            "  -o, --output FILE    result (.vtkhdf), written atomically\n"
            "  --annulus FILE       prescribed annulus displacement (point array \"displacement\")\n"
            "  --set S.K=V          override one setting (repeatable)\n"
            "  -v, -q               more / less output;  -h  this help\n");
}

/* Returns 0 ok, 2 usage error (reported), -1 help printed. */
static int parse(int argc, char **argv, forward_ctrl *c)
{
    int bad = 0;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        int has_next = i + 1 < argc;
        if (!strcmp(a, "-h") || !strcmp(a, "--help")) {
            usage(stdout);
            return -1;
        } else if (!strcmp(a, "-v"))
            c->verbosity = FIN_VERBOSE;
        else if (!strcmp(a, "-q"))
            c->verbosity = FIN_QUIET;
        else if ((!strcmp(a, "-c") || !strcmp(a, "--config")) && has_next)
            c->config_path = argv[++i];
        else if ((!strcmp(a, "-o") || !strcmp(a, "--output")) && has_next)
            c->output_path = argv[++i];
        else if (!strcmp(a, "--annulus") && has_next)
            c->annulus_path = argv[++i];
        else if (!strcmp(a, "--set") && has_next) {
            if (c->n_sets == MAX_SETS) {
                fin_error(FIN_ERR_USAGE, "more than %d --set options", MAX_SETS);
                bad = 1;
                i++;
            } else
                c->sets[c->n_sets++] = argv[++i];
        } else if (a[0] == '-') {
            fin_error(FIN_ERR_USAGE, "unknown option or missing value: %s", a);
            bad = 1;
        } else if (!c->mesh_path)
            c->mesh_path = a;
        else {
            fin_error(FIN_ERR_USAGE, "unexpected argument: %s", a);
            bad = 1;
        }
    }
    if (!c->mesh_path) {
        fin_error(FIN_ERR_USAGE, "no input mesh given");
        bad = 1;
    }
    if (!c->output_path) {
        fin_error(FIN_ERR_USAGE, "no output given (-o forward.vtkhdf)");
        bad = 1;
    }
    if (bad)
        usage(stderr);
    return bad ? 2 : 0;
}

static int material_from_config(const fin_config *cfg, fin_material *m)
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

static int check_finite(const fin_mesh *mesh)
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

static int run(const forward_ctrl *c)
{
    int status = FIN_OK;
    fin_config *cfg = NULL;
    fin_mesh *mesh = NULL, *annulus = NULL, *out = NULL;
    fin_model *model = NULL;
    fin_newton_result result;
    double *current = NULL, t_begin = omp_get_wtime();
    memset(&result, 0, sizeof result);

    if (c->config_path)
        FIN_TRY(fin_config_read(c->config_path, &cfg));
    else
        FIN_TRY(fin_config_create_default(&cfg));
    for (int i = 0; i < c->n_sets; i++)
        FIN_TRY(fin_config_set(cfg, c->sets[i]));
    FIN_TRY(fin_mesh_read(c->mesh_path, &mesh));
    FIN_TRY(fin_model_create(mesh, &model));

    fin_material material;
    FIN_TRY(material_from_config(cfg, &material));
    int points = (int)fin_config_int(cfg, "material", "thickness_points");
    if (points != 2 && points != 3) {
        status = fin_error(FIN_ERR_INPUT, "%s: [material] thickness_points = %d: the shell integrates with 2 or 3 points",
                           c->config_path ? c->config_path : "settings", points);
        goto cleanup;
    }
    const char *nodes = fin_config_string(cfg, "material", "shell_nodes");
    double offset = !strcmp(nodes, "atrial") ? 1.0 : !strcmp(nodes, "ventricular") ? -1.0 : 0.0;
    FIN_TRY(fin_model_set_section(model, 0, fin_config_real(cfg, "material", "thickness"), offset,
                                  points, &material));

    /* annulus: pinned or prescribed */
    size_t n_annulus = 0;
    const double *prescribed = NULL;
    if (fin_config_bool(cfg, "loads", "annulus_motion")) {
        if (!c->annulus_path) {
            status = fin_error(FIN_ERR_USAGE, "[loads] annulus_motion = yes needs --annulus annulus_disp.vtkhdf");
            goto cleanup;
        }
        FIN_TRY(fin_mesh_read(c->annulus_path, &annulus));
        fin_array *u = fin_mesh_point_array(annulus, "displacement");
        if (!u || u->type != FIN_ARRAY_REAL || u->components != 3 ||
            annulus->n_points != mesh->n_points) {
            status = fin_error(FIN_ERR_INPUT,
                               "%s: expected a point array \"displacement\" (3 components) on the %zu points of %s",
                               c->annulus_path, mesh->n_points, c->mesh_path);
            goto cleanup;
        }
        prescribed = u->reals;
    } else if (c->annulus_path)
        fin_warning("--annulus given but [loads] annulus_motion = no: the annulus is pinned");
    FIN_TRY(fin_loads_constrain_tagged(model, mesh, "annulus", prescribed, &n_annulus));
    if (n_annulus == 0) {
        status = fin_error(FIN_ERR_INPUT, "%s: no node is tagged \"annulus\": nothing holds the leaflets",
                           c->mesh_path);
        goto cleanup;
    }
    if (fin_config_bool(cfg, "loads", "prescribed_free_edge")) {
        status = fin_error(FIN_ERR_INPUT, "[loads] prescribed_free_edge is not implemented yet");
        goto cleanup;
    }
    if (fin_config_bool(cfg, "chordae", "enabled")) {
        status = fin_error(FIN_ERR_INPUT, "[chordae] enabled = yes: chordae springs are not implemented in finesse-forward yet");
        goto cleanup;
    }
    double sign = !strcmp(fin_config_string(cfg, "loads", "pressure_face"), "atrial") ? -1.0 : 1.0;
    model->pressure = sign * fin_config_real(cfg, "loads", "pressure");
    double cef = fin_config_real(cfg, "loads", "cef_force"), cef_dir[3] = {0, 0, 0}, cef_len = 0;
    if (cef > 0.0)
        FIN_TRY(fin_loads_cef(model, mesh, cef, cef_dir, &cef_len));
    model->threads = (int)fin_config_int(cfg, "solver", "threads");
    FIN_TRY(fin_model_finalize(model));

    fin_newton_settings s;
    fin_newton_settings_default(&s);
    const char *analysis = fin_config_string(cfg, "solver", "analysis");
    if (strcmp(analysis, "static") != 0)
        fin_warning("[solver] analysis = %s is not implemented yet: running a static analysis (no inertia)",
                    analysis);
    s.displacement_tolerance = fin_config_real(cfg, "solver", "displacement_tolerance");
    s.energy_tolerance = fin_config_real(cfg, "solver", "energy_tolerance");
    s.residual_tolerance = fin_config_real(cfg, "solver", "residual_tolerance");
    if (s.energy_tolerance == 0.0)
        s.energy_tolerance = INFINITY;
    if (s.residual_tolerance == 0.0)
        s.residual_tolerance = INFINITY;
    s.line_search_tolerance = fin_config_bool(cfg, "solver", "line_search")
                                  ? fin_config_real(cfg, "solver", "line_search_tolerance")
                                  : 0.0;
    s.max_iterations = (int)fin_config_int(cfg, "solver", "max_iterations");
    s.target_iterations = (int)fin_config_int(cfg, "solver", "target_iterations");
    s.initial_step = fin_config_real(cfg, "solver", "static_initial_step");
    s.min_step = fin_config_real(cfg, "solver", "static_min_step");
    s.max_step = fin_config_real(cfg, "solver", "static_max_step");
    s.max_increment = fin_config_real(cfg, "solver", "max_increment");
    const char *ls = fin_config_string(cfg, "solver", "linear_solver");
    s.solver = !strcmp(ls, "cholmod") ? FIN_SOLVER_CHOLMOD
               : !strcmp(ls, "umfpack") ? FIN_SOLVER_UMFPACK
                                        : FIN_SOLVER_AUTO;
    fin_info("%zu nodes, %zu elements, %zu equations, %zu annulus nodes%s", model->n_nodes,
             model->n_elements, model->n_eq, n_annulus, prescribed ? " (prescribed)" : " (pinned)");
    status = fin_newton_solve(model, &s, &result);
    if (status != FIN_OK)
        goto cleanup;

    /* output */
    FIN_TRY(fin_mesh_copy(mesh, &out));
    FIN_TRY(add_point_vectors(out, "displacement", 3, model->state, 6, 0));
    double *d = fin_malloc(3 * model->n_nodes * sizeof *d);
    if (!d) {
        status = fin_error(FIN_ERR_MEMORY, "out of memory (output)");
        goto cleanup;
    }
    fin_array *stretch = NULL;
    status = fin_mesh_add_point_array(out, "thickness_stretch", FIN_ARRAY_REAL, 1, &stretch);
    for (size_t a = 0; a < model->n_nodes && status == FIN_OK; a++) {
        double l = 0.0;
        for (int k = 0; k < 3; k++) {
            d[3 * a + k] = model->D[3 * a + k] + model->state[6 * a + 3 + k];
            l += d[3 * a + k] * d[3 * a + k];
        }
        stretch->reals[a] = sqrt(l);
    }
    if (status == FIN_OK)
        status = add_point_vectors(out, "director", 3, d, 3, 0);
    fin_free(d);
    FIN_TRY(status);
    FIN_TRY(add_point_vectors(out, "director_reference", 3, model->D, 3, 0));
    fin_array *alpha = NULL;
    FIN_TRY(fin_mesh_add_cell_array(out, "eas_alpha", FIN_ARRAY_REAL, 1, &alpha));
    memcpy(alpha->reals, model->alpha, model->n_elements * sizeof *alpha->reals);
    FIN_TRY(fin_mesh_current_points(out, &current));
    FIN_TRY(fin_strain_mesh(out, current));

    json_t *meta = json_object(), *steps = json_array(), *totals = json_object();
    for (size_t i = 0; i < result.n_steps; i++) {
        const fin_step_record *r = &result.steps[i];
        json_array_append_new(steps, json_pack("{s:f,s:f,s:i,s:i,s:f,s:f,s:f,s:f}", "time", r->time,
                                               "dt", r->dt, "iterations", r->iterations, "cuts",
                                               r->cuts, "residual", r->residual, "energy",
                                               r->energy, "displacement", r->displacement,
                                               "wall_time", r->seconds));
    }
    json_object_set_new(totals, "wall_time", json_real(omp_get_wtime() - t_begin));
    json_object_set_new(totals, "solve_wall_time", json_real(result.seconds_total));
    json_object_set_new(totals, "steps", json_integer((json_int_t)result.n_steps));
    json_object_set_new(totals, "iterations", json_integer(result.total_iterations));
    json_object_set_new(totals, "failed_attempts", json_integer(result.failed_attempts));
    json_object_set_new(totals, "assemblies", json_integer(result.assemblies));
    json_object_set_new(totals, "factorizations", json_integer(result.solver.factorizations));
    json_object_set_new(totals, "symbolic_analyses", json_integer(result.solver.symbolic_analyses));
    json_object_set_new(totals, "time_assembly", json_real(result.seconds_assembly));
    json_object_set_new(totals, "time_factorization",
                        json_real(result.solver.seconds_factor + result.solver.seconds_symbolic));
    json_object_set_new(totals, "time_solve", json_real(result.solver.seconds_solve));
    json_object_set_new(totals, "linear_solver",
                        json_string(result.solver.last_method ? result.solver.last_method : ""));
    json_object_set_new(totals, "equations", json_integer((json_int_t)model->n_eq));
    json_object_set_new(meta, "settings", fin_config_to_json(cfg));
    json_object_set_new(meta, "analysis_run", json_string("static"));
    json_object_set_new(meta, "mesh", json_string(c->mesh_path));
    if (c->annulus_path && prescribed)
        json_object_set_new(meta, "annulus", json_string(c->annulus_path));
    if (cef > 0.0) {
        json_object_set_new(meta, "cef_direction", json_pack("[f,f,f]", cef_dir[0], cef_dir[1], cef_dir[2]));
        json_object_set_new(meta, "cef_free_edge_length", json_real(cef_len));
    }
    json_object_set_new(meta, "history", steps);
    json_object_set_new(meta, "totals", totals);
    FIN_TRY(fin_mesh_set_metadata(out, "forward", meta));
    FIN_TRY(check_finite(out));
    FIN_TRY(fin_mesh_write(out, c->output_path, FIN_SPACE_LPS));
    fin_info("converged: %zu steps, %ld iterations, %ld factorizations, %.3f s (assembly %.3f s, "
             "factorization %.3f s, solve %.3f s)",
             result.n_steps, result.total_iterations, result.solver.factorizations,
             result.seconds_total, result.seconds_assembly,
             result.solver.seconds_factor + result.solver.seconds_symbolic,
             result.solver.seconds_solve);
cleanup:
    fin_free(current);
    fin_newton_result_free(&result);
    fin_model_destroy(&model);
    fin_mesh_destroy(&out);
    fin_mesh_destroy(&annulus);
    fin_mesh_destroy(&mesh);
    fin_config_destroy(&cfg);
    return status;
}

int main(int argc, char **argv)
{
    forward_ctrl c;
    memset(&c, 0, sizeof c);
    fin_log_init("finesse-forward");
    int p = parse(argc, argv, &c);
    if (p < 0)
        return 0;
    if (p > 0)
        return 2;
    fin_log_set_verbosity(c.verbosity);
    int status = run(&c);
    if (status == FIN_ERR_USAGE)
        return 2;
    return status == FIN_OK ? 0 : 1;
}
