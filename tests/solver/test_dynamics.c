/* test_dynamics.c: implicit dynamics (dynamics.c, newton.c with settings.dynamic).
 *
 *  - generalized-alpha parameters against Chung & Hulbert's closed forms;
 *  - lumped mass: the total equals rho h A, the rotary inertia rho h^3/12 A;
 *  - free vibration of a cantilever strip (small amplitude): the period of
 *    the tip motion against Euler-Bernoulli's first mode
 *    omega_1 = 1.8751^2 sqrt(E I / (rho b h L^4)); energy kept by the
 *    average-acceleration rule (conserving for a linear system) and
 *    decaying, never growing, with rho_inf = 0.5;
 *  - a plate thrown at a fixed plate bounces off it: with contact the total
 *    energy (kinetic + strain + contact) never exceeds the initial one;
 *  - a pressurised clamped disc with mass-proportional damping settles on
 *    the static solution;
 *  - the work balance initial + W = kinetic + stored + damping + numerical
 *    (dynamics.h) on that disc loaded by every kind of force the model has
 *    (follower pressure, a nodal force, a hook's force, a chordae spring):
 *    with Newmark and no damping "numerical" is the trapezoidal error and
 *    falls at second order with dt; with damping and generalized-alpha it
 *    is >= 0 (never energy created), and the settled disc's stored energy
 *    equals W - D - numerical.
 */
#include "dynamics.h"
#include "log.h"
#include "model.h"
#include "newton.h"
#include "test.h"

#include "mesh_gen.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static void quiet(void)
{
    fin_log_set_verbosity(getenv("FINESSE_TEST_VERBOSE") ? FIN_VERBOSE : FIN_QUIET);
}

static void test_parameters(void)
{
    double am, af, b, g;
    fin_integrator_parameters(1.0, 0, &am, &af, &b, &g);
    TEST_CLOSE(am, 0.5, 1e-15, 0, "rho 1: alpha_m 1/2 (trapezoidal)");
    TEST_CLOSE(af, 0.5, 1e-15, 0, "rho 1: alpha_f 1/2");
    TEST_CLOSE(b, 0.25, 1e-15, 0, "rho 1: beta 1/4");
    TEST_CLOSE(g, 0.5, 1e-15, 0, "rho 1: gamma 1/2");
    fin_integrator_parameters(0.0, 0, &am, &af, &b, &g);
    TEST_CLOSE(am, -1.0, 1e-15, 0, "rho 0: alpha_m -1 (Chung-Hulbert)");
    TEST_CLOSE(af, 0.0, 1e-15, 0, "rho 0: alpha_f 0");
    TEST_CLOSE(g, 1.5, 1e-15, 0, "rho 0: gamma 3/2");
    TEST_CLOSE(b, 1.0, 1e-15, 0, "rho 0: beta 1");
    fin_integrator_parameters(0.5, 1, &am, &af, &b, &g);
    TEST_CHECK(am == 0.0 && af == 0.0 && b == 0.25 && g == 0.5, "newmark: average acceleration");
}

static fin_material svk(double E)
{
    fin_material mat;
    memset(&mat, 0, sizeof mat);
    mat.model = FIN_MATERIAL_SVK;
    mat.mu = E / 2.0; /* nu = 0 */
    return mat;
}

static void test_lumped_mass(void)
{
    quiet();
    const double L = 10.0, b = 2.0, h = 0.1, rho = 3.0;
    fin_mesh *mesh = NULL;
    fin_model *model = NULL;
    TEST_OK(test_mesh_strip(L, b, 7, 3, &mesh));
    TEST_OK(fin_model_create(mesh, &model));
    fin_material mat = svk(1e3);
    TEST_OK(fin_model_set_section(model, 0, h, 0.0, 2, &mat));
    TEST_OK(fin_model_finalize(model));
    double *mass = calloc(model->n_eq, sizeof *mass);
    TEST_OK(fin_dynamics_lumped_mass(model, rho, mass));
    double translational = 0.0, rotary = 0.0;
    for (size_t a = 0; a < model->n_nodes; a++) {
        translational += mass[model->eq[6 * a]];
        rotary += mass[model->eq[6 * a + 3]];
    }
    TEST_CLOSE(translational, rho * h * L * b, 0, 1e-13, "sum of nodal masses = rho h A (round-off)");
    TEST_CLOSE(rotary, rho * h * h * h / 12.0 * L * b, 0, 1e-13, "director inertia rho h^3/12 A (round-off)");
    free(mass);
    /* zero density: refused with a message naming the setting */
    double *m2 = calloc(model->n_eq, sizeof *m2);
    fin_log_capture(1);
    int refused = fin_dynamics_lumped_mass(model, 0.0, m2);
    fin_log_capture(0);
    TEST_CHECK(refused == FIN_ERR_INPUT, "density 0 refused");
    TEST_CHECK(strstr(fin_last_error(), "density") != NULL, "message names the density");
    fin_clear_error();
    free(m2);
    fin_model_destroy(&model);
    fin_mesh_destroy(&mesh);
}

/* Tip history of the cantilever (mean w of the tip nodes). */
typedef struct tip_history {
    const fin_mesh *mesh;
    double L;
    int n;
    double t[4096], w[4096];
} tip_history;

static int record_tip(void *context, const fin_model *model, double time)
{
    tip_history *h = context;
    double w = 0.0;
    int k = 0;
    for (size_t a = 0; a < h->mesh->n_points; a++)
        if (h->mesh->points[3 * a] > h->L - 1e-9) {
            w += model->state[6 * a + 2];
            k++;
        }
    if (h->n < 4096) {
        h->t[h->n] = time;
        h->w[h->n] = w / k;
        h->n++;
    }
    return FIN_OK;
}

/* Free vibration from an initial velocity v0 (x/L)^2 in z; returns the period
 * (mean spacing of the upward zero crossings) and the energy history range. */
static void vibrate(int newmark, double rho_inf, double *period, double *energy_max_rel,
                    double *energy_end_rel)
{
    const double L = 10.0, b = 1.0, h = 0.1, E = 1.2e6, rho = 0.1, v0 = 0.2; /* mm/s: tip amplitude ~ 0.06 mm = L/170 */
    const double omega = 1.8751040687 * 1.8751040687 * sqrt(E * b * h * h * h / 12.0 / (rho * b * h * L * L * L * L));
    const double T = 2.0 * M_PI / omega;
    fin_mesh *mesh = NULL;
    fin_model *model = NULL;
    fin_newton_result r;
    memset(&r, 0, sizeof r);
    TEST_OK(test_mesh_strip(L, b, 32, 1, &mesh));
    TEST_OK(fin_model_create(mesh, &model));
    fin_material mat = svk(E);
    TEST_OK(fin_model_set_section(model, 0, h, 0.0, 2, &mat));
    for (size_t a = 0; a < mesh->n_points; a++)
        if (mesh->points[3 * a] < 1e-12)
            for (int k = 0; k < 6; k++)
                fin_model_fix(model, a, k, 0.0);
    TEST_OK(fin_model_finalize(model));
    double *v = calloc(6 * model->n_nodes, sizeof *v);
    for (size_t a = 0; a < mesh->n_points; a++) {
        double x = mesh->points[3 * a] / L;
        v[6 * a + 2] = v0 * x * x;
        v[6 * a + 3] = -v0 * 2.0 * x / L; /* director follows the slope rate: d = (-w', 0, 1) */
    }
    fin_dynamic_settings dyn;
    memset(&dyn, 0, sizeof dyn);
    dyn.end_time = 3.2 * T;
    dyn.ramp_time = 0.0;
    dyn.dt_initial = dyn.dt_max = T / 100.0;
    dyn.dt_min = T / 1e4;
    dyn.newmark = newmark;
    dyn.rho_inf = rho_inf;
    dyn.density = rho;
    dyn.initial_velocity = v;
    fin_newton_settings s;
    fin_newton_settings_default(&s);
    s.dynamic = &dyn;
    s.line_search_tolerance = 0.0;
    tip_history *hist = calloc(1, sizeof *hist);
    hist->mesh = mesh;
    hist->L = L;
    s.on_step = record_tip;
    s.context = hist;
    TEST_OK(fin_newton_solve(model, &s, &r));
    /* upward zero crossings after the start (w ~ A sin(omega t)) */
    double crossings[16];
    int nc = 0;
    for (int i = 1; i < hist->n && nc < 16; i++)
        if (hist->w[i - 1] < 0.0 && hist->w[i] >= 0.0)
            crossings[nc++] = hist->t[i - 1] + (hist->t[i] - hist->t[i - 1]) * (-hist->w[i - 1]) /
                                                   (hist->w[i] - hist->w[i - 1]);
    TEST_CHECK(nc >= 2, "at least two full periods (%d upward crossings)", nc);
    *period = nc >= 2 ? (crossings[nc - 1] - crossings[0]) / (nc - 1) / T : 0.0;
    /* energies: the initial one from the initial velocity */
    double *mass = calloc(model->n_eq, sizeof *mass);
    TEST_OK(fin_dynamics_lumped_mass(model, rho, mass));
    double e0 = 0.0;
    for (size_t i = 0; i < 6 * model->n_nodes; i++)
        if (model->eq[i] >= 0)
            e0 += 0.5 * mass[model->eq[i]] * v[i] * v[i];
    double emax = 0.0;
    for (size_t k = 0; k < r.n_steps; k++)
        emax = fmax(emax, r.steps[k].stored_energy + r.steps[k].kinetic_energy);
    *energy_max_rel = emax / e0;
    *energy_end_rel = (r.steps[r.n_steps - 1].stored_energy + r.steps[r.n_steps - 1].kinetic_energy) / e0;
    if (getenv("FINESSE_TEST_VERBOSE"))
        printf("vibration newmark %d rho %.2f: period/T_EB %.5f, E max/E0 %.6f, E end/E0 %.6f, %zu steps, "
               "%ld iterations\n",
               newmark, rho_inf, *period, *energy_max_rel, *energy_end_rel, r.n_steps, r.total_iterations);
    free(mass);
    free(hist);
    free(v);
    fin_newton_result_free(&r);
    fin_model_destroy(&model);
    fin_mesh_destroy(&mesh);
}

static void test_cantilever_vibration(void)
{
    quiet();
    double period, emax, eend;
    vibrate(1, 0.0, &period, &emax, &eend);
    /* 32 bilinear elements with lumped mass and dt = T/100 (Newmark's period
     * elongation (omega dt)^2/12 = 3e-4): within 1 % of the beam's first mode. */
    TEST_CLOSE(period, 1.0, 0, 0.01, "Newmark: first bending period of the beam within 1 %");
    /* trapezoidal rule: energy conserving for linear systems; the amplitude
     * (tip ~ 5e-3 L) leaves a geometric nonlinearity far below 1e-3 */
    TEST_CLOSE(emax, 1.0, 1e-3, 0, "Newmark: energy kept within 1e-3 (linear regime)");
    TEST_CLOSE(eend, 1.0, 1e-3, 0, "Newmark: final energy within 1e-3");
    vibrate(0, 0.5, &period, &emax, &eend);
    TEST_CLOSE(period, 1.0, 0, 0.01, "generalized-alpha 0.5: low mode period within 1 %");
    TEST_CHECK(emax <= 1.0 + 1e-6, "generalized-alpha never adds energy (max/E0 %.8f)", emax);
    TEST_CHECK(eend < 1.0, "generalized-alpha dissipates (E end/E0 %.6f)", eend);
}

/* Pin the translations of the disc's rim nodes (radius R). */
static void pin_rim(fin_model *model, const fin_mesh *mesh, double R)
{
    for (size_t a = 0; a < mesh->n_points; a++)
        if (hypot(mesh->points[3 * a], mesh->points[3 * a + 1]) > R - 1e-9)
            for (int k = 0; k < 3; k++)
                fin_model_fix(model, a, k, 0.0);
}

/* The mesh node nearest to (x, y) in the plane. */
static size_t nearest_node(const fin_mesh *mesh, double x, double y)
{
    size_t best_node = 0;
    double best = INFINITY;
    for (size_t a = 0; a < mesh->n_points; a++) {
        double d = hypot(mesh->points[3 * a] - x, mesh->points[3 * a + 1] - y);
        if (d < best) {
            best = d;
            best_node = a;
        }
    }
    return best_node;
}

/* The clamped disc under pressure (R 5 mm, h 0.2 mm, 2 kPa, 4 x 4 + rim mesh),
 * not yet finalized; @p apex gets its centre node. */
static void pressurised_disc(fin_mesh **mesh, fin_model **model, size_t *apex)
{
    const double R = 5.0;
    TEST_OK(test_mesh_disc(R, 4, 4, 0, mesh));
    TEST_OK(fin_model_create(*mesh, model));
    fin_material mat;
    memset(&mat, 0, sizeof mat);
    mat.model = FIN_MATERIAL_NEO_HOOKEAN;
    mat.mu = 0.04; /* MPa; E 0.1 MPa, nu 0.25 (any: the runs are compared with each other) */
    mat.lambda = 0.04;
    TEST_OK(fin_model_set_section(*model, 0, 0.2, 0.0, 2, &mat));
    (*model)->pressure = 0.002;
    pin_rim(*model, *mesh, R);
    *apex = nearest_node(*mesh, 0.0, 0.0);
}

/* A pressurised clamped disc, dynamic with damping, ends at the static answer. */
static void disc_apex(int dynamic, double *apex_w)
{
    *apex_w = 0.0;
    fin_mesh *mesh = NULL;
    fin_model *model = NULL;
    fin_newton_result r;
    memset(&r, 0, sizeof r);
    size_t apex;
    pressurised_disc(&mesh, &model, &apex);
    TEST_OK(fin_model_finalize(model));
    fin_newton_settings s;
    fin_newton_settings_default(&s);
    fin_dynamic_settings dyn;
    memset(&dyn, 0, sizeof dyn);
    if (dynamic) {
        dyn.end_time = 0.2;
        dyn.ramp_time = 0.05;
        dyn.dt_initial = 1e-3;
        dyn.dt_max = 5e-3;
        dyn.dt_min = 1e-7;
        dyn.rho_inf = 0.5;
        dyn.density = 1e-9;
        dyn.rayleigh_alpha = 200.0; /* 1/s: strong, so that 0.15 s after the ramp the
                                       motion has died out (e^-15 of it) */
        s.dynamic = &dyn;
    }
    TEST_OK(fin_newton_solve(model, &s, &r));
    double w = model->state[6 * apex + 2];
    *apex_w = w;
    if (getenv("FINESSE_TEST_VERBOSE"))
        printf("disc %s: apex %.6f mm, %zu steps, %ld iterations, kinetic at end %.3g N mm\n",
               dynamic ? "dynamic" : "static", w, r.n_steps, r.total_iterations,
               r.n_steps ? r.steps[r.n_steps - 1].kinetic_energy : 0.0);
    fin_newton_result_free(&r);
    fin_model_destroy(&model);
    fin_mesh_destroy(&mesh);
}

static void test_damped_disc_settles(void)
{
    quiet();
    double ws, wd;
    disc_apex(0, &ws);
    disc_apex(1, &wd);
    TEST_CHECK(fabs(ws) > 0.1, "the disc deflects (%g mm)", ws);
    /* 15 damping time constants after the ramp: the rest of the motion is e^-15 */
    TEST_CLOSE(wd, ws, 0, 1e-4, "damped dynamic run ends at the static apex (relative 1e-4)");
}

/* Predictor fallback (newton.c): a hook that fails every evaluation of a state
 * other than the last accepted one, from the first evaluation past load factor
 * 0.5 on, until it sees that state itself, which only the order-0 predictor
 * (q_n) gives; then it is done.  The step past 0.5 must go 2 -> 1 -> 0 (two
 * fallbacks, no cut) and the run end where the untrapped one does. */
typedef struct predictor_trap {
    int armed, done;
    long failures;
} predictor_trap;

static int trap_assemble(void *context, const fin_model *model, const double *state, double time, double *R,
                         int tangent)
{
    (void)R;
    (void)tangent;
    predictor_trap *trap = context;
    if (trap->done || time <= 0.5)
        return FIN_OK;
    trap->armed = 1;
    for (size_t i = 0; i < 6 * model->n_nodes; i++)
        if (model->eq[i] >= 0 && state[i] != model->state[i]) {
            trap->failures++;
            return FIN_ERR_NUMERIC;
        }
    trap->done = 1;
    return FIN_OK;
}

static void trapped_disc(int trapped, double *apex_w, fin_newton_result *r, predictor_trap *trap)
{
    fin_mesh *mesh = NULL;
    fin_model *model = NULL;
    memset(r, 0, sizeof *r);
    size_t apex;
    pressurised_disc(&mesh, &model, &apex);
    if (trapped)
        TEST_OK(fin_model_add_hook(model, trap_assemble, trap, 0));
    TEST_OK(fin_model_finalize(model));
    fin_newton_settings s;
    fin_newton_settings_default(&s);
    fin_dynamic_settings dyn;
    memset(&dyn, 0, sizeof dyn);
    dyn.end_time = 0.1;
    dyn.ramp_time = 0.05;
    dyn.dt_initial = 5e-3;
    dyn.dt_max = 5e-3;
    dyn.dt_min = 1e-7;
    dyn.rho_inf = 0.5;
    dyn.density = 1e-9;
    dyn.rayleigh_alpha = 200.0;
    s.dynamic = &dyn;
    TEST_OK(fin_newton_solve(model, &s, r));
    *apex_w = model->state[6 * apex + 2];
    fin_model_destroy(&model);
    fin_mesh_destroy(&mesh);
}

static void test_predictor_fallback(void)
{
    quiet();
    predictor_trap trap = {0, 0, 0};
    fin_newton_result plain, trapped;
    double w_plain, w_trapped;
    trapped_disc(0, &w_plain, &plain, NULL);
    trapped_disc(1, &w_trapped, &trapped, &trap);
    TEST_CHECK(trap.armed && trap.done, "the trap saw the order-0 predictor (armed %d, done %d)", trap.armed,
               trap.done);
    TEST_CHECK(trap.failures == 2, "two predicted states refused (orders 2 and 1): %ld", trap.failures);
    TEST_CHECK(trapped.predictor_fallbacks == 2, "two fallbacks recorded: %ld", trapped.predictor_fallbacks);
    TEST_CHECK(trapped.failed_attempts == plain.failed_attempts,
               "no step cut for it (failed attempts %ld, untrapped %ld)", trapped.failed_attempts,
               plain.failed_attempts);
    TEST_CHECK(plain.predictor_fallbacks == 0, "no fallback without the trap (%ld)", plain.predictor_fallbacks);
    /* the same equilibrium path to the Newton tolerance (dtol 1e-4 of the increment) */
    TEST_CLOSE(w_trapped, w_plain, 0, 1e-5, "same apex with and without the fallbacks");
    fin_newton_result_free(&plain);
    fin_newton_result_free(&trapped);
}

/* A hook that pushes the apex with a constant force from t = 0 on: the start
 * state is out of balance (as the enforcement's first state, where the
 * forward's contact forces are gone and the pressure is held). */
static int push_assemble(void *context, const fin_model *model, const double *state, double time, double *R,
                         int tangent)
{
    (void)state;
    (void)time;
    (void)tangent;
    const double *push = context;
    int64_t q = model->eq[6 * (int64_t)push[0] + 2];
    if (R && q >= 0)
        R[q] -= push[1];
    return FIN_OK;
}

/* The clamped Lee-Sacks disc (R 5 mm, h 0.2 mm, 4 x 4 + rim) with push_assemble
 * pushing its apex by push[1] N; sets push[0] to the apex node; finalized. */
static void pushed_disc(double push[2], fin_mesh **mesh, fin_model **model)
{
    TEST_OK(test_mesh_disc(5.0, 4, 4, 0, mesh));
    TEST_OK(fin_model_create(*mesh, model));
    fin_material mat;
    memset(&mat, 0, sizeof mat);
    mat.model = FIN_MATERIAL_LEE_SACKS;
    mat.c0 = 0.1, mat.c1 = 2.0, mat.c2 = 0.3, mat.k = 10.0;
    TEST_OK(fin_model_set_section(*model, 0, 0.2, 0.0, 2, &mat));
    pin_rim(*model, *mesh, 5.0);
    push[0] = (double)nearest_node(*mesh, 0.0, 0.0);
    TEST_OK(fin_model_add_hook(*model, push_assemble, push, 0));
    TEST_OK(fin_model_finalize(*model));
}

/* The wild-predictor guard (newton.c WILD_PREDICTOR): a Lee-Sacks disc at rest
 * with a constant 0.02 N on its apex and a light density, so that the start
 * acceleration over the first step, dt^2/2 f/m, lifts the apex by ~3 mm in the
 * order-2 predictor: residual 4e9 N, exp(c2 (I1 - 3)^2) large, against the
 * start state's 0.02 N.  The guard refuses it for the order-1 predictor at
 * once: one fallback, no cut, the one step converged (10 iterations).  Without
 * the guard (measured, WILD_PREDICTOR set to 1e300): no fallback, the step cut
 * once after 25 iterations, 31 in all. */
static void test_wild_predictor_refused(void)
{
    quiet();
    fin_mesh *mesh = NULL;
    fin_model *model = NULL;
    double push[2] = {0.0, 0.02};
    pushed_disc(push, &mesh, &model);
    fin_newton_settings s;
    fin_newton_settings_default(&s);
    fin_dynamic_settings dyn;
    memset(&dyn, 0, sizeof dyn);
    dyn.end_time = 1e-3;
    dyn.ramp_time = 1e-3;
    dyn.dt_initial = 1e-3;
    dyn.dt_max = 1e-3;
    dyn.dt_min = 1e-9;
    dyn.rho_inf = 0.0;
    dyn.density = 1e-8; /* t/mm^3: apex mass ~3e-9 t, so dt^2/2 f/m ~ 3 mm */
    dyn.rayleigh_alpha = 1e4;
    s.dynamic = &dyn;
    fin_newton_result r;
    memset(&r, 0, sizeof r);
    TEST_OK(fin_newton_solve(model, &s, &r));
    if (getenv("FINESSE_TEST_VERBOSE"))
        printf("wild predictor: %zu steps, %ld iterations, %ld fallbacks, %ld failed attempts, apex %.4g mm\n",
               r.n_steps, r.total_iterations, r.predictor_fallbacks, r.failed_attempts,
               model->state[6 * (size_t)push[0] + 2]);
    TEST_CHECK(r.predictor_fallbacks >= 1, "the wild predicted state refused (%ld fallbacks)",
               r.predictor_fallbacks);
    TEST_CHECK(r.failed_attempts == 0, "no step cut for it (%ld failed attempts)", r.failed_attempts);
    TEST_CHECK(r.n_steps == 1, "one step (%zu)", r.n_steps);
    fin_newton_result_free(&r);
    fin_model_destroy(&model);
    fin_mesh_destroy(&mesh);
}

/* The start acceleration (dynamics.c, "Start"): the clamped Lee-Sacks disc at
 * rest with a tiny constant force on its apex (1e-7 N: the response is linear,
 * its geometric nonlinearity (w/h)^2 ~ 1e-12), one step dt with damping c.  The
 * first step with the consistent a0 is that with a0 = 0 times
 *     (1 - am)/(2 beta) - c dt (1 - af)(1 - gamma/(2 beta))
 * (both solve K_eff dq = f x factor with the same K_eff): 1 - c dt/4 for
 * rho_inf = 0 (c dt = 10: -1.5, the step reversed), and for rho_inf = 0.5
 * and Newmark checked from their parameters.  Tolerance 1e-6 relative: the
 * linear problem converges to round-off (2 iterations). */
static void first_step_apex(double rho_inf, int newmark, double c, double dt, int zero_a0, double *w)
{
    *w = 0.0;
    fin_mesh *mesh = NULL;
    fin_model *model = NULL;
    double push[2] = {0.0, 1e-7};
    pushed_disc(push, &mesh, &model);
    fin_newton_settings s;
    fin_newton_settings_default(&s);
    fin_dynamic_settings dyn;
    memset(&dyn, 0, sizeof dyn);
    dyn.end_time = dt;
    dyn.ramp_time = dt;
    dyn.dt_initial = dt;
    dyn.dt_max = dt;
    dyn.dt_min = 1e-3 * dt;
    dyn.rho_inf = rho_inf;
    dyn.newmark = newmark;
    dyn.density = 1e-9;
    dyn.rayleigh_alpha = c;
    dyn.zero_initial_acceleration = zero_a0;
    s.dynamic = &dyn;
    fin_newton_result r;
    memset(&r, 0, sizeof r);
    TEST_OK(fin_newton_solve(model, &s, &r));
    TEST_CHECK(r.n_steps == 1 && r.failed_attempts == 0, "one step, not cut (%zu steps, %ld cuts)", r.n_steps,
               r.failed_attempts);
    *w = model->state[6 * (size_t)push[0] + 2];
    fin_newton_result_free(&r);
    fin_model_destroy(&model);
    fin_mesh_destroy(&mesh);
}

static void test_start_acceleration(void)
{
    quiet();
    const struct {
        double rho_inf;
        int newmark;
        double c, dt;
    } runs[] = {{0.0, 0, 1e5, 1e-4}, {0.0, 0, 1e3, 1e-3}, {0.5, 0, 1e4, 1e-3}, {0.0, 1, 1e4, 1e-3}};
    for (size_t k = 0; k < sizeof runs / sizeof runs[0]; k++) {
        double am, af, beta, gamma;
        fin_integrator_parameters(runs[k].rho_inf, runs[k].newmark, &am, &af, &beta, &gamma);
        double factor = (1.0 - am) / (2.0 * beta) - runs[k].c * runs[k].dt * (1.0 - af) * (1.0 - gamma / (2.0 * beta));
        double w_zero, w_consistent;
        first_step_apex(runs[k].rho_inf, runs[k].newmark, runs[k].c, runs[k].dt, 1, &w_zero);
        first_step_apex(runs[k].rho_inf, runs[k].newmark, runs[k].c, runs[k].dt, 0, &w_consistent);
        if (getenv("FINESSE_TEST_VERBOSE"))
            printf("start rho_inf %g newmark %d c dt %g: w(a0 = 0) %.6e, w(consistent) %.6e, ratio %.9f, "
                   "closed form %.9f\n",
                   runs[k].rho_inf, runs[k].newmark, runs[k].c * runs[k].dt, w_zero, w_consistent,
                   w_consistent / w_zero, factor);
        TEST_CHECK(w_zero > 0.0, "a0 = 0: the first step goes with the force (%g mm)", w_zero);
        TEST_CLOSE(w_consistent / w_zero, factor, 1e-6, 1e-9, "consistent-a0 first step / zero-a0 first step");
    }
}

/* A hook that pulls one node with a constant force ramped by the load factor
 * (like a CEF): R -= lambda f. */
typedef struct pull_hook {
    int64_t node;
    double force[3];
} pull_hook;

static int pull_assemble(void *context, const fin_model *model, const double *state, double time, double *R,
                         int tangent)
{
    (void)state;
    (void)tangent;
    const pull_hook *p = context;
    if (R)
        for (int k = 0; k < 3; k++) {
            int64_t q = model->eq[6 * p->node + k];
            if (q >= 0)
                R[q] -= fmin(time, 1.0) * p->force[k];
        }
    return FIN_OK;
}

typedef struct balance_run {
    double W, D, K, U, numerical, numerical_min, D_from_kinetic;
    size_t steps;
} balance_run;

/* The clamped disc of disc_apex under pressure, plus (when @p all_loads) a
 * nodal force and a hook force on two off-centre nodes and a chordae spring
 * from the apex to a point below; dynamic run with the given integrator,
 * damping and step.  The balance from the last step record. */
static void balance(int newmark, double rho_inf, double damping, double dt, double end_time, int all_loads,
                    balance_run *out)
{
    const double R = 5.0, h = 0.2, p = 0.002;
    fin_mesh *mesh = NULL;
    fin_model *model = NULL;
    fin_newton_result r;
    memset(&r, 0, sizeof r);
    memset(out, 0, sizeof *out);
    TEST_OK(test_mesh_disc(R, 4, 4, 0, &mesh));
    TEST_OK(fin_model_create(mesh, &model));
    fin_material mat;
    memset(&mat, 0, sizeof mat);
    mat.model = FIN_MATERIAL_NEO_HOOKEAN;
    mat.mu = 1.0; /* MPa: stiff enough that the undamped disc stays in the moderately nonlinear range */
    mat.lambda = 1.0;
    TEST_OK(fin_model_set_section(model, 0, h, 0.0, 2, &mat));
    model->pressure = p;
    pin_rim(model, mesh, R);
    size_t apex = nearest_node(mesh, 0.0, 0.0), off1 = nearest_node(mesh, 2.0, 0.0),
           off2 = nearest_node(mesh, -2.0, 1.0);
    pull_hook hook = {(int64_t)off2, {0.0, 0.0, -0.002}};
    if (all_loads) {
        model->force = calloc(6 * model->n_nodes, sizeof *model->force);
        model->force[6 * off1 + 2] = 0.002;  /* N, up with the pressure */
        model->force[6 * off1 + 0] = 0.001; /* and sideways */
        fin_model_spring sp = {(int64_t)apex, -1, {0.0, 0.0, -10.0}, 10.0 / 1.02, {0.005, 1.0, 1.05}};
        TEST_OK(fin_model_add_spring(model, &sp)); /* taut from the start, stretched further as the apex rises */
        TEST_OK(fin_model_add_hook(model, pull_assemble, &hook, 0));
    }
    TEST_OK(fin_model_finalize(model));
    fin_newton_settings s;
    fin_newton_settings_default(&s);
    s.displacement_tolerance = 1e-10; /* the balance is of the discrete equations: solve them tightly */
    s.residual_tolerance = 1e-10;
    fin_dynamic_settings dyn;
    memset(&dyn, 0, sizeof dyn);
    dyn.end_time = end_time;
    dyn.ramp_time = 0.05;
    dyn.dt_initial = dyn.dt_max = dt;
    dyn.dt_min = dt * 1e-3;
    dyn.newmark = newmark;
    dyn.rho_inf = rho_inf;
    /* 1e-5 tonne/mm^3 (1e4 times tissue): the disc's vibration then has periods of
     * ~10 ms that dt 1-2 ms resolves (Newmark's energy behaviour needs that; with
     * 1e-9 and these steps the undamped disc inverts its elements) */
    dyn.density = 1e-5;
    dyn.rayleigh_alpha = damping;
    s.dynamic = &dyn;
    TEST_OK(fin_newton_solve(model, &s, &r));
    const fin_step_record *last = &r.steps[r.n_steps - 1];
    out->W = last->external_work;
    out->D = last->damping_work;
    out->K = last->kinetic_energy;
    out->U = last->stored_energy;
    out->numerical = last->numerical_dissipation;
    out->numerical_min = 0.0;
    for (size_t k = 0; k < r.n_steps; k++)
        out->numerical_min = fmin(out->numerical_min, r.steps[k].numerical_dissipation);
    out->steps = r.n_steps;
    /* mass-proportional damping dissipates 2 c K per unit time: the trapezoid of
     * the kinetic-energy history, independent of dynamics.c's dq . c M v sum */
    double k_prev = 0.0, t_prev = 0.0; /* the disc starts at rest */
    for (size_t k = 0; k < r.n_steps; k++) {
        out->D_from_kinetic += damping * (k_prev + r.steps[k].kinetic_energy) * (r.steps[k].time - t_prev);
        k_prev = r.steps[k].kinetic_energy;
        t_prev = r.steps[k].time;
    }
    if (getenv("FINESSE_TEST_VERBOSE"))
        printf("balance newmark %d rho %.2f c %g dt %g loads %d: W %.6g D %.6g K %.6g U %.6g numerical %.3g "
               "(min %.3g), %zu steps; D from 2cK %.6g\n", newmark, rho_inf, damping, dt, all_loads, out->W, out->D, out->K,
               out->U, out->numerical, out->numerical_min, r.n_steps, out->D_from_kinetic);
    fin_newton_result_free(&r);
    fin_model_destroy(&model);
    fin_mesh_destroy(&mesh);
}

static void test_work_balance(void)
{
    quiet();
    balance_run a, b, c;
    /* Newmark, no damping, every load kind: the disc vibrates about its loaded
     * shape; "numerical" is the trapezoidal error of the internal forces */
    balance(1, 0.0, 0.0, 2e-3, 0.1, 1, &a);
    balance(1, 0.0, 0.0, 1e-3, 0.1, 1, &b);
    TEST_CHECK(a.W > 0.0 && a.K > 0.0 && a.U > 0.0, "the loads do work (%.3g) and the disc moves (K %.3g)", a.W,
               a.K);
    TEST_CHECK(a.D == 0.0, "no damping work without damping");
    TEST_CHECK(fabs(b.numerical) <= 1e-3 * b.W,
               "Newmark: balance closes to 1e-3 of the work (numerical %.3g of W %.3g)", b.numerical, b.W);
    /* second order: halving dt divides the error by ~4; 3 leaves room for the
     * error's oscillation with the phase of the vibration at end_time */
    TEST_CHECK(fabs(b.numerical) * 3.0 <= fabs(a.numerical),
               "Newmark: the balance error falls at second order (%.3g at dt 2e-3, %.3g at 1e-3)",
               a.numerical, b.numerical);
    /* generalized-alpha and damping, settled: W = U + D + numerical with the
     * kinetic energy gone; numerical >= 0 at every step (never energy created)
     * beyond the trapezoidal error, bounded by the Newmark run's */
    balance(0, 0.5, 200.0, 1e-3, 0.2, 1, &c);
    TEST_CHECK(c.D > 0.5 * c.W, "damping takes most of the work (D %.3g of W %.3g)", c.D, c.W);
    TEST_CHECK(c.numerical_min >= -1e-3 * c.W,
               "generalized-alpha with damping: no energy created beyond 1e-3 of W (min %.3g)", c.numerical_min);
    TEST_CHECK(c.numerical <= 1e-2 * c.W, "and little dissipated by the integrator (%.3g of W %.3g)",
               c.numerical, c.W);
    TEST_CLOSE(c.D, c.D_from_kinetic, 0.0, 2e-3,
               "damping work = integral of 2 c K dt (trapezoid of the step records; 2e-3: two second-order rules, measured 1e-4 apart)");
}

TEST_MAIN(TEST(test_predictor_fallback), TEST(test_wild_predictor_refused), TEST(test_start_acceleration), TEST(test_parameters), TEST(test_lumped_mass), TEST(test_cantilever_vibration),
          TEST(test_damped_disc_settles), TEST(test_work_balance))
