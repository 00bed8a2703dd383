/* test_contact_solver.c: contact and chordae inside the model and the Newton
 * solver (model.c, newton.c, setup.c), against closed forms.
 *
 * - Contact patch test: a stiff flat plate pressed by a uniform pressure p
 *   onto a fixed plate of the same extent (matching and non-matching
 *   meshes): the contact pressure at every node equals p (issue 6: 1 %).
 * - Stacked plates: two identical simply supported plates, the top one
 *   loaded by q: each carries q/2, so both deflect like one plate under q/2
 *   (issue 6: 2 %), compared with our own single-plate run and with the
 *   Kirchhoff plate value w = 0.00406 (q/2) a^4 / D (Timoshenko &
 *   Woinowsky-Krieger, Table 8, nu = 0.3).
 * - Contact off: a TC1-like disc builds no contact structure.
 * - Chordae: a pressurised disc held by a chord from its centre to a point
 *   below; at the solution the shell's own residual at the chord node equals
 *   the chord force of the law (spring.h) evaluated independently here.
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#include "config.h"
#include "contact.h"
#include "log.h"
#include "mesh.h"
#include "mesh_gen.h"
#include "model.h"
#include "newton.h"
#include "setup.h"
#include "test.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* measured values, printed with FIN_TEST_VERBOSE=1 */
#define NOTE(...)                                                                   \
    do {                                                                            \
        if (getenv("FIN_TEST_VERBOSE")) {                                           \
            fprintf(stderr, __VA_ARGS__);                                           \
            fputc('\n', stderr);                                                    \
        }                                                                           \
    } while (0)

static fin_material neo_hookean(double youngs, double poisson)
{
    fin_material m;
    memset(&m, 0, sizeof m);
    m.model = FIN_MATERIAL_NEO_HOOKEAN;
    m.mu = youngs / (2 * (1 + poisson));
    m.lambda = youngs * poisson / ((1 + poisson) * (1 - 2 * poisson));
    return m;
}

/* Two square grids on [0, a]^2: nb x nb at z = 0 (nodes first), nt x nt at
 * z = zt (nt = 0: none).  Both with normal +z. */
static int plate_pair(double a, int nb, int nt, double zt, fin_mesh **out)
{
    fin_mesh *mesh = NULL;
    int status = fin_mesh_create(&mesh);
    if (status)
        return status;
    size_t n1 = (size_t)(nb + 1) * (size_t)(nb + 1), n2 = nt ? (size_t)(nt + 1) * (size_t)(nt + 1) : 0;
    double *xyz = calloc(3 * (n1 + n2), sizeof *xyz);
    for (int plate = 0; plate < (nt ? 2 : 1); plate++) {
        int n = plate ? nt : nb;
        size_t base = plate ? n1 : 0;
        for (int j = 0; j <= n; j++)
            for (int i = 0; i <= n; i++) {
                size_t p = base + (size_t)j * (size_t)(n + 1) + (size_t)i;
                xyz[3 * p] = a * i / n;
                xyz[3 * p + 1] = a * j / n;
                xyz[3 * p + 2] = plate ? zt : 0.0;
            }
    }
    status = fin_mesh_set_points(mesh, n1 + n2, xyz);
    free(xyz);
    for (int plate = 0; plate < (nt ? 2 : 1) && !status; plate++) {
        int n = plate ? nt : nb;
        int64_t base = plate ? (int64_t)n1 : 0;
        for (int j = 0; j < n && !status; j++)
            for (int i = 0; i < n && !status; i++) {
                int64_t p = base + (int64_t)j * (n + 1) + i;
                int64_t ids[4] = {p, p + 1, p + n + 2, p + n + 1};
                status = fin_mesh_add_cell(mesh, FIN_CELL_QUAD, 4, ids);
            }
    }
    if (status)
        fin_mesh_destroy(&mesh);
    *out = mesh;
    return status;
}

/* Contact over all nodes with thickness h and penalty eps_A (N/mm^3). */
static int add_contact(fin_model *model, double h, double eps)
{
    double *hh = calloc(model->n_nodes, sizeof *hh), *ee = calloc(model->n_nodes, sizeof *ee);
    for (size_t a = 0; a < model->n_nodes; a++) {
        hh[a] = h;
        ee[a] = eps;
    }
    fin_contact_settings cs;
    fin_contact_settings_default(&cs);
    fin_contact *ct = NULL;
    int status = fin_contact_create(model->n_nodes, model->X, model->n_elements, model->conn, hh, ee,
                                    &cs, &ct);
    free(hh);
    free(ee);
    if (status)
        return status;
    return fin_model_set_contact(model, ct);
}

/* Patch test: top plate (stiff, in-plane fixed) pressed onto the fixed bottom one. */
static void patch_case(int nb, int nt, int augmentations)
{
    const double a = 10.0, h = 0.4, eps = 1.0, p = 1e-3, pen0 = 1e-4;
    fin_mesh *mesh = NULL;
    fin_model *model = NULL;
    fin_newton_result result;
    memset(&result, 0, sizeof result);
    TEST_OK(plate_pair(a, nb, nt, h - pen0, &mesh));
    TEST_OK(fin_model_create(mesh, &model));
    size_t n1 = (size_t)(nb + 1) * (size_t)(nb + 1), e1 = (size_t)nb * (size_t)nb;
    fin_material soft = neo_hookean(1.0, 0.3), stiff = neo_hookean(1e5, 0.3);
    TEST_OK(fin_model_set_section(model, 0, h, 0.0, 2, &soft));
    TEST_OK(fin_model_set_section(model, 1, h, 0.0, 2, &stiff));
    model->pressure_on = calloc(model->n_elements, 1);
    for (size_t e = e1; e < model->n_elements; e++) {
        model->element_section[e] = 1;
        model->pressure_on[e] = 1;
    }
    model->pressure = -p; /* along -normal = -z: onto the bottom plate */
    for (size_t node = 0; node < model->n_nodes; node++)
        for (int d = 0; d < (node < n1 ? 6 : 2); d++)
            fin_model_fix(model, node, d, 0.0);
    TEST_OK(add_contact(model, h, eps));
    TEST_OK(fin_model_finalize(model));
    fin_newton_settings s;
    fin_newton_settings_default(&s);
    s.initial_step = 1.0;
    s.contact_augmentations = augmentations;
    s.contact_al_tolerance = 1e-3;
    int st = fin_newton_solve(model, &s, &result);
    TEST_CHECK(st == FIN_OK, "patch %d/%d: solve failed: %s", nb, nt, fin_last_error());
    double *gap = calloc(model->n_nodes, sizeof *gap), *pr = calloc(model->n_nodes, sizeof *pr);
    fin_contact_gap_field(model->contact, gap, pr);
    double worst = 0.0;
    size_t in_contact = 0;
    for (size_t node = 0; node < model->n_nodes; node++) {
        in_contact += pr[node] > 0.0;
        worst = fmax(worst, fabs(pr[node] - p) / p);
    }
    double uz = model->state[6 * n1 + 2];
    free(gap);
    free(pr);
    NOTE("patch %dx%d on %dx%d: %zu of %zu nodes in contact, worst |p_c - p|/p %.3g, top uz %.4g",
                nt, nt, nb, nb, in_contact, model->n_nodes, worst, uz);
    TEST_CHECK(in_contact == model->n_nodes, "patch %d/%d: %zu of %zu nodes in contact", nb, nt,
               in_contact, model->n_nodes);
    TEST_CLOSE(worst, 0.0, 0.01, 0.0, "issue 6: uniform contact pressure = applied within 1 %");
    if (augmentations == 0)
        TEST_CLOSE(uz, -(p / eps - pen0), 0.01 * p / eps, 0.0,
                   "rigid translation to the penetration p / eps_A (1 % of it)");
    else {
        NOTE("augmented: %ld passes, penetration %.3g mm (penalty only: %.3g)",
             result.contact_augmentations, pen0 - uz, p / eps);
        TEST_CHECK(result.contact_augmentations >= 1, "no augmentation pass");
        TEST_CLOSE(pen0 - uz, 0.0, 0.05 * p / eps, 0.0,
                   "augmented Lagrangian: penetration below 5 % of the penalty-only one");
    }
    fin_newton_result_free(&result);
    fin_model_destroy(&model);
    fin_mesh_destroy(&mesh);
}

static void test_patch_matching(void)
{
    patch_case(8, 8, 0);
}

static void test_patch_augmented(void)
{
    patch_case(8, 8, 6);
}

static void test_patch_non_matching(void)
{
    patch_case(10, 7, 0);
}

/* Centre deflection of a simply supported plate (or pair) under pressure q on the top plate. */
static int stacked_run(int two, double q, int n, double *w_bottom, double *w_top, long *iterations)
{
    const double a = 10.0, h = 0.4, E = 1.0;
    int status = FIN_OK;
    fin_mesh *mesh = NULL;
    fin_model *model = NULL;
    fin_newton_result result;
    memset(&result, 0, sizeof result);
    FIN_TRY(plate_pair(a, n, two ? n : 0, h, &mesh));
    FIN_TRY(fin_model_create(mesh, &model));
    fin_material mat = neo_hookean(E, 0.3);
    FIN_TRY(fin_model_set_section(model, 0, h, 0.0, 2, &mat));
    size_t n1 = (size_t)(n + 1) * (size_t)(n + 1), e1 = (size_t)n * (size_t)n;
    model->pressure_on = fin_calloc(model->n_elements, 1);
    for (size_t e = two ? e1 : 0; e < model->n_elements; e++)
        model->pressure_on[e] = 1;
    model->pressure = -q;
    for (size_t node = 0; node < model->n_nodes; node++) {
        const double *x = model->X + 3 * node;
        if (x[0] < 1e-9 || x[1] < 1e-9 || x[0] > a - 1e-9 || x[1] > a - 1e-9)
            for (int d = 0; d < 3; d++)
                fin_model_fix(model, node, d, 0.0);
    }
    if (two)
        FIN_TRY(add_contact(model, h, fin_contact_auto_penalty(E, h, 10.0)));
    FIN_TRY(fin_model_finalize(model));
    fin_newton_settings s;
    fin_newton_settings_default(&s);
    s.initial_step = 1.0;
    FIN_TRY(fin_newton_solve(model, &s, &result));
    size_t centre = (size_t)(n / 2) * (size_t)(n + 1) + (size_t)(n / 2);
    *w_bottom = -model->state[6 * centre + 2];
    *w_top = two ? -model->state[6 * (n1 + centre) + 2] : *w_bottom;
    *iterations = result.total_iterations;
cleanup:
    fin_newton_result_free(&result);
    fin_model_destroy(&model);
    fin_mesh_destroy(&mesh);
    return status;
}

static void test_stacked_plates(void)
{
    const int n = 12;
    const double a = 10.0, h = 0.4, E = 1.0, nu = 0.3;
    const double D = E * h * h * h / (12.0 * (1.0 - nu * nu));
    /* q such that one plate under q/2 deflects about h/20 (small deflection) */
    const double q_half = 0.02 / (0.00406 * pow(a, 4) / D), q = 2.0 * q_half;
    double wb = 0, wt = 0, ws = 0, dummy = 0;
    long it2 = 0, it1 = 0;
    TEST_OK(stacked_run(1, q, n, &wb, &wt, &it2));
    TEST_OK(stacked_run(0, q_half, n, &ws, &dummy, &it1));
    double w_theory = 0.00406 * q_half * pow(a, 4) / D;
    NOTE("stacked: bottom %.6g top %.6g (%ld iterations); single under q/2 %.6g (%ld); "
                "Kirchhoff %.6g", wb, wt, it2, ws, it1, w_theory);
    TEST_CLOSE(wb, ws, 0.0, 0.02, "issue 6: each plate carries half the load, 2 %");
    TEST_CLOSE(wt, ws, 0.0, 0.02, "issue 6: each plate carries half the load, 2 %");
    TEST_CLOSE(ws, w_theory, 0.0, 0.02,
               "Kirchhoff value 0.00406 q a^4/D (table value to 3 digits), 12 x 12 mesh: 2 %");
}

/* A TC1-like disc through fin_setup_model: no contact structure unless asked for. */
static void test_contact_off_by_default(void)
{
    fin_mesh *mesh = NULL;
    fin_model *model = NULL;
    fin_config *cfg = NULL;
    fin_setup_info info;
    TEST_OK(test_mesh_disc(10.0, 6, 4, 0, &mesh));
    TEST_OK(fin_config_create_default(&cfg));
    TEST_OK(fin_setup_model(cfg, mesh, "disc", NULL, NULL, &model, &info));
    TEST_CHECK(model->contact == NULL && info.contact == 0 && model->contact_x == NULL,
               "contact built for a case without [contact] enabled");
    TEST_OK(fin_model_finalize(model));
    TEST_OK(fin_model_assemble(model, model->state, 0.5, NULL, 1, NULL, NULL));
    TEST_CHECK(model->contact_rebuilds == 0, "contact pattern rebuilt without contact");
    fin_mesh *out = NULL;
    json_t *js = NULL;
    TEST_OK(fin_mesh_copy(mesh, &out));
    TEST_OK(fin_setup_contact_output(out, model, &js));
    TEST_CHECK(js == NULL && !fin_mesh_point_array(out, "contact_gap"),
               "contact output written without contact");
    fin_mesh_destroy(&out);
    fin_model_destroy(&model);
    TEST_OK(fin_config_set(cfg, "contact.enabled=yes"));
    TEST_OK(fin_setup_model(cfg, mesh, "disc", NULL, NULL, &model, &info));
    TEST_CHECK(model->contact != NULL && info.contact == 1, "[contact] enabled built no contact");
    fin_model_destroy(&model);
    fin_config_destroy(&cfg);
    fin_mesh_destroy(&mesh);
}

/* The chordae law, written out here independently of spring.c (spring.h). */
static double chord_law(double F, double ss, double st, double s)
{
    if (s <= ss)
        return 0.0;
    if (s <= st)
        return F * (s - ss) * (s - ss) / ((st - ss) * (st - ss));
    return F + 2.0 * F / (st - ss) * (s - st);
}

static void test_chordae_force_stretch(void)
{
    fin_mesh *mesh = NULL;
    fin_model *model = NULL;
    fin_config *cfg = NULL;
    fin_setup_info info;
    fin_newton_result result;
    memset(&result, 0, sizeof result);
    char path[1024], set[1200];
    TEST_OK(test_mesh_disc(10.0, 6, 4, 0, &mesh));
    /* the centre node (0, 0, 0) is the chord's "free edge" node */
    fin_array *fe = NULL;
    TEST_OK(fin_mesh_add_point_array(mesh, "free_edge", FIN_ARRAY_INT, 1, &fe));
    size_t centre = 3 * 7 + 3;
    TEST_CHECK(fabs(mesh->points[3 * centre]) + fabs(mesh->points[3 * centre + 1]) < 1e-12,
               "disc centre node");
    fe->ints[centre] = 1;
    const double tip[3] = {0.0, 0.0, -5.0}, F = 0.5, ss = 1.01, st = 1.03;
    snprintf(path, sizeof path, "%s/chordae.json", test_tmp_dir());
    FILE *f = fopen(path, "w");
    TEST_CHECK(f != NULL, "cannot write %s", path);
    fprintf(f, "{\"format\": \"finesse-chordae\", \"version\": 1, \"units\": \"mm\", "
               "\"papillary_tips\": [{\"label\": \"P\", \"position\": [%g, %g, %g]}], "
               "\"chordae\": [{\"insertion\": [0.2, -0.1, 0.0], \"tip\": 0, \"rest_length\": 5.0}]}\n",
            tip[0], tip[1], tip[2]);
    fclose(f);
    TEST_OK(fin_config_create_default(&cfg));
    snprintf(set, sizeof set, "case.chordae=%s", path);
    TEST_OK(fin_config_set(cfg, set));
    TEST_OK(fin_config_set(cfg, "chordae.enabled=yes"));
    TEST_OK(fin_config_set(cfg, "chordae.force=500 mN"));
    TEST_OK(fin_config_set(cfg, "loads.pressure=13.3 kPa"));
    TEST_OK(fin_setup_model(cfg, mesh, "disc", NULL, NULL, &model, &info));
    TEST_CHECK(info.chordae == 1 && model->n_springs == 1, "one chord expected, %zu", info.chordae);
    TEST_CHECK(model->springs[0].node == (int64_t)centre && model->springs[0].node_b < 0,
               "the chord joins the free-edge node nearest its insertion point");
    TEST_CLOSE(model->springs[0].rest_length, 5.0, 1e-12, 0.0, "rest length = reference distance");
    TEST_CLOSE(model->springs[0].law.force_taut, F, 1e-15, 0.0, "500 mN in N");
    TEST_OK(fin_model_finalize(model));
    fin_newton_settings s;
    fin_setup_newton_settings(cfg, &s);
    TEST_OK(fin_newton_solve(model, &s, &result));
    double x[3], r = 0.0;
    for (int k = 0; k < 3; k++) {
        x[k] = model->X[3 * centre + k] + model->state[6 * centre + k];
        r += (x[k] - tip[k]) * (x[k] - tip[k]);
    }
    r = sqrt(r);
    double stretch = r / 5.0, force = chord_law(F, ss, st, stretch);
    /* the shell's own residual at the node (springs removed) balances the chord */
    size_t ns = model->n_springs;
    model->n_springs = 0;
    double *R = calloc(model->n_eq, sizeof *R);
    TEST_OK(fin_model_assemble(model, model->state, 1.0, R, 0, NULL, NULL));
    model->n_springs = ns;
    double rs[3], fs[3], err = 0.0;
    for (int k = 0; k < 3; k++) {
        rs[k] = R[model->eq[6 * centre + k]];
        fs[k] = -force * (x[k] - tip[k]) / r; /* the chord pulls the node toward the tip */
        err = fmax(err, fabs(rs[k] - fs[k]));
    }
    free(R);
    NOTE("chord: stretch %.6f, law force %.6g N, shell residual (%.6g %.6g %.6g)", stretch,
                force, rs[0], rs[1], rs[2]);
    TEST_CHECK(stretch > ss, "the chord should be taut (stretch %.5f)", stretch);
    TEST_CLOSE(err, 0.0, 1e-6 * force, 0.0,
               "equilibrium at the chord node to the Newton residual tolerance (1e-6 of the force)");
    /* the forward stage's chordae report: the law written out above */
    json_t *cj = fin_setup_chordae_json(model);
    TEST_CHECK(cj && json_integer_value(json_object_get(cj, "springs")) == 1 &&
                   json_integer_value(json_object_get(cj, "taut")) == 1,
               "one taut spring reported");
    TEST_CLOSE(json_real_value(json_object_get(cj, "total")), force, 0.0, 1e-12, "reported tension = law (round-off)");
    json_t *res = json_object_get(cj, "resultant");
    for (int k = 0; k < 3; k++)
        TEST_CLOSE(json_real_value(json_array_get(res, (size_t)k)), fs[k], 1e-12, 1e-12,
                   "resultant: the pull toward the tip");
    json_decref(cj);
    fin_newton_result_free(&result);
    fin_model_destroy(&model);
    fin_config_destroy(&cfg);
    fin_mesh_destroy(&mesh);
}


/* on_step: the smallest contact gap over the run */
static int record_min_gap(void *context, const fin_model *model, double time)
{
    (void)time;
    fin_contact_stats cst;
    fin_contact_get_stats(model->contact, &cst);
    double *min_gap = context;
    *min_gap = fmin(*min_gap, cst.min_gap);
    return FIN_OK;
}

/* Energy in a dynamic impact (issue 6): a free plate thrown at a fixed one
 * bounces off it.  Penalty 0.1 E/h: contact stiffness 8 N/mm on a 3.2e-9 t
 * plate, omega = 5e4 rad/s, so the impact lasts pi/omega = 6e-5 s, the
 * penetration v0/omega = 4e-3 mm = 2 % of h.  Returns the largest and
 * smallest total energy (kinetic + strain + contact) over the run relative
 * to the initial kinetic one, the smallest gap and the final mean
 * displacement of the thrown plate. */
static void impact(double dt, double rho_inf, double *emax, double *emin, double *min_gap, double *z_end)
{
    const double a = 4.0, h = 0.2, v0 = 200.0, rho = 1e-9, gap0 = 0.01;
    fin_mesh *mesh = NULL;
    fin_model *model = NULL;
    fin_newton_result result;
    memset(&result, 0, sizeof result);
    int nb = 4, nt = 4;
    TEST_OK(plate_pair(a, nb, nt, h + gap0, &mesh));
    TEST_OK(fin_model_create(mesh, &model));
    size_t n1 = (size_t)(nb + 1) * (size_t)(nb + 1);
    fin_material mat = neo_hookean(1.0, 0.3);
    TEST_OK(fin_model_set_section(model, 0, h, 0.0, 2, &mat));
    for (size_t node = 0; node < n1; node++)
        for (int d = 0; d < 6; d++)
            fin_model_fix(model, node, d, 0.0);
    TEST_OK(add_contact(model, h, fin_contact_auto_penalty(1.0, h, 0.1)));
    TEST_OK(fin_model_finalize(model));
    double *v = calloc(6 * model->n_nodes, sizeof *v);
    for (size_t node = n1; node < model->n_nodes; node++)
        v[6 * node + 2] = -v0; /* mm/s toward the bottom plate */
    fin_dynamic_settings dyn;
    memset(&dyn, 0, sizeof dyn);
    dyn.end_time = 2.5e-4; /* free flight over gap0 5e-5 s, impact 6e-5 s, flight back */
    dyn.dt_initial = dyn.dt_max = dt;
    dyn.dt_min = 1e-10;
    dyn.rho_inf = rho_inf;
    dyn.density = rho;
    dyn.initial_velocity = v;
    fin_newton_settings s;
    fin_newton_settings_default(&s);
    s.dynamic = &dyn;
    *min_gap = INFINITY;
    s.on_step = record_min_gap;
    s.context = min_gap;
    TEST_OK(fin_newton_solve(model, &s, &result));
    double e0 = 0.5 * rho * h * a * a * v0 * v0;
    *emax = 0.0;
    *emin = INFINITY;
    for (size_t k = 0; k < result.n_steps; k++) {
        double e = result.steps[k].stored_energy + result.steps[k].kinetic_energy;
        *emax = fmax(*emax, e / e0);
        *emin = fmin(*emin, e / e0);
    }
    *z_end = 0.0;
    for (size_t node = n1; node < model->n_nodes; node++)
        *z_end += model->state[6 * node + 2] / (double)(model->n_nodes - n1);
    NOTE("impact dt %.3g rho_inf %.2f: max %.7f E0, min %.5f E0, min gap %.3g mm, mean top displacement at end "
         "%.4g mm, %zu steps, %ld iterations", dt, rho_inf, *emax, *emin, *min_gap, *z_end, result.n_steps,
         result.total_iterations);
    free(v);
    fin_newton_result_free(&result);
    fin_model_destroy(&model);
    fin_mesh_destroy(&mesh);
}

/* Contact does not inject energy: the total energy may exceed the initial
 * one only by the time-discretization error at the activation kink (a pair
 * switches on inside a step), which must vanish under refinement at second
 * order (measured: 2.1e-3 at dt 2.5e-6, 3.0e-4 at 1e-6: ratio 7 for a step
 * ratio 2.5, (2.5)^2 = 6.25), and not at all with generalized-alpha's
 * largest dissipation (rho_inf 0).  Through the contact the total stays
 * >= 0.95 E0 (contact energy counted, the resolved impact barely damped),
 * no node passes through (gap >= -5 % of h) and the plate comes back. */
static void test_impact_energy(void)
{
    const double h = 0.2;
    double emax1, emin1, gap1, z1, emax2, emin2, gap2, z2, emax0, emin0, gap0, z0;
    impact(2.5e-6, 0.5, &emax1, &emin1, &gap1, &z1);
    impact(1e-6, 0.5, &emax2, &emin2, &gap2, &z2);
    impact(2.5e-6, 0.0, &emax0, &emin0, &gap0, &z0);
    TEST_CHECK(emax1 - 1.0 < 5e-3, "energy excess %.3g at dt 2.5e-6 below 5e-3", emax1 - 1.0);
    TEST_CHECK(emax2 - 1.0 <= (emax1 - 1.0) / 4.0 + 1e-9,
               "energy excess falls at second order: %.3g at dt 1e-6 vs %.3g at 2.5e-6 (want ratio >= 4)",
               emax2 - 1.0, emax1 - 1.0);
    TEST_CHECK(emax0 <= 1.0 + 1e-6, "rho_inf 0: no energy added (max %.8f E0)", emax0);
    TEST_CHECK(emin1 >= 0.95 && emin2 >= 0.95, "energy kept through the contact (min %.4f, %.4f E0)", emin1,
               emin2);
    TEST_CHECK(gap1 >= -0.05 * h && gap2 >= -0.05 * h && gap0 >= -0.05 * h,
               "no pass-through: smallest gaps %.3g %.3g %.3g mm >= -5 %% of h", gap1, gap2, gap0);
    TEST_CHECK(z1 > 0.0 && z2 > 0.0 && z0 > 0.0, "the plate bounced back above its start (%.4g %.4g %.4g mm)",
               z1, z2, z0);
}

TEST_MAIN(TEST(test_impact_energy), TEST(test_patch_matching), TEST(test_patch_non_matching), TEST(test_patch_augmented), TEST(test_stacked_plates),
          TEST(test_contact_off_by_default), TEST(test_chordae_force_stretch))
