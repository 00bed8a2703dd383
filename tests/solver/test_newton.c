/* test_newton.c: follower pressure, global assembly, Newton solver.
 *
 * Pressure force and stiffness against finite differences; the assembled
 * global tangent (shell + pressure + springs, unsymmetric) against finite
 * differences of the assembled residual; quadratic convergence of Newton;
 * prescribed displacements; a clean failure past a limit load.
 */
#include "log.h"
#include "model.h"
#include "newton.h"
#include "pressure.h"
#include "test.h"

#include "mesh_gen.h"

#include <stdlib.h>
#include <string.h>

static double frand(unsigned *seed)
{
    *seed = *seed * 1103515245u + 12345u;
    return ((*seed >> 8) & 0xffffff) / (double)0xffffff * 2.0 - 1.0;
}

static void quiet(void)
{
    fin_log_set_verbosity(getenv("FINESSE_TEST_VERBOSE") ? FIN_VERBOSE : FIN_QUIET);
}

static void test_pressure_finite_differences(void)
{
    unsigned seed = 7u;
    double x[12], f[12], K[144], fp[12], fm[12];
    for (int i = 0; i < 12; i++)
        x[i] = frand(&seed);
    x[3] += 2, x[6] += 2, x[7] += 2, x[10] += 2;
    fin_pressure_quad(x, 0.7, f, K);
    double err = 0.0, scale = 0.0;
    for (int j = 0; j < 12; j++) {
        double h = 1e-6;
        x[j] += h;
        fin_pressure_quad(x, 0.7, fp, NULL);
        x[j] -= 2 * h;
        fin_pressure_quad(x, 0.7, fm, NULL);
        x[j] += h;
        for (int i = 0; i < 12; i++) {
            double d = (fp[i] - fm[i]) / (2 * h) - K[12 * i + j];
            err += d * d;
            scale += K[12 * i + j] * K[12 * i + j];
        }
    }
    /* f is quadratic in x: central differences are exact up to round-off. */
    TEST_CHECK(sqrt(err / scale) <= 1e-8, "pressure stiffness vs FD: relative error %.3g",
               sqrt(err / scale));
    /* total force = p * area vector for a flat face */
    double flat[12] = {0, 0, 0, 2, 0, 0, 2, 1, 0, 0, 1, 0}, total = 0.0;
    fin_pressure_quad(flat, 0.5, f, NULL);
    for (int a = 0; a < 4; a++)
        total += f[3 * a + 2];
    TEST_CLOSE(total, 0.5 * 2.0, 1e-14, 0.0, "p * area of a 2 x 1 face, exact");
}

static fin_material neo_hookean(double youngs, double poisson)
{
    fin_material m;
    memset(&m, 0, sizeof m);
    m.model = FIN_MATERIAL_NEO_HOOKEAN;
    m.mu = youngs / (2 * (1 + poisson));
    m.lambda = youngs * poisson / ((1 + poisson) * (1 - 2 * poisson));
    return m;
}

static void test_global_tangent_finite_differences(void)
{
    fin_mesh *mesh = NULL;
    fin_model *model = NULL;
    double *R = NULL, *Rp = NULL, *Rm = NULL, *col = NULL, *e = NULL, *state = NULL;
    TEST_OK(test_mesh_disc(1.0, 4, 2, 0, &mesh));
    TEST_OK(fin_model_create(mesh, &model));
    fin_material mat = neo_hookean(1.0, 0.45);
    TEST_OK(fin_model_set_section(model, 0, 0.05, 1.0, 2, &mat));
    fin_array *rim = fin_mesh_point_array(mesh, "annulus");
    for (size_t a = 0; a < mesh->n_points; a++)
        if (rim->ints[a])
            for (int k = 0; k < 3; k++)
                fin_model_fix(model, a, k, 0.0);
    model->pressure = 0.01;
    fin_model_spring spring = {0, -1, {0.1, 0.2, 1.5}, 1.0, {0.5, 1.0, 1.2}};
    TEST_OK(fin_model_add_spring(model, &spring));
    TEST_OK(fin_model_finalize(model));
    size_t n = model->n_eq, nd = 6 * model->n_nodes;
    R = calloc(n, sizeof *R), Rp = calloc(n, sizeof *Rp), Rm = calloc(n, sizeof *Rm);
    col = calloc(n, sizeof *col), e = calloc(n, sizeof *e), state = calloc(nd, sizeof *state);
    unsigned seed = 3u;
    for (size_t i = 0; i < nd; i++)
        if (model->eq[i] >= 0)
            state[i] = (i % 6 < 3 ? 0.05 : 0.05) * frand(&seed);
    TEST_OK(fin_model_assemble(model, state, 0.8, R, 1, NULL, NULL));
    double err = 0.0, scale = 0.0;
    for (size_t i = 0; i < nd; i++) {
        int64_t j = model->eq[i];
        if (j < 0)
            continue;
        double h = 1e-6, keep = state[i];
        state[i] = keep + h;
        TEST_OK(fin_model_assemble(model, state, 0.8, Rp, 0, NULL, NULL));
        state[i] = keep - h;
        TEST_OK(fin_model_assemble(model, state, 0.8, Rm, 0, NULL, NULL));
        state[i] = keep;
        memset(e, 0, n * sizeof *e);
        e[j] = 1.0;
        fin_sparse_multiply(model->K, e, col);
        for (size_t r = 0; r < n; r++) {
            double d = (Rp[r] - Rm[r]) / (2 * h) - col[r];
            err += d * d;
            scale += col[r] * col[r];
        }
    }
    double rel = sqrt(err / scale);
    /* Central differences, h = 1e-6: truncation ~1e-12, round-off ~1e-10. */
    TEST_CHECK(rel <= 1e-6, "global tangent vs FD of residual: relative error %.3g", rel);
    /* Pressure on a surface with a fixed rim is conservative: the assembled
     * free-free tangent is symmetric (round-off only) although each face block is not. */
    TEST_CHECK(fin_sparse_asymmetry(model->K) <= 1e-10, "asymmetry %.3g", fin_sparse_asymmetry(model->K));
    free(R), free(Rp), free(Rm), free(col), free(e), free(state);
    fin_model_destroy(&model);
    fin_mesh_destroy(&mesh);
}

/* Cantilever 10 x 1 x 0.1 (Sze et al. 3.1), SVK nu = 0, end shear P on the tip nodes. */
static int cantilever_model(double P, fin_mesh **mesh_out, fin_model **out)
{
    fin_mesh *mesh = NULL;
    fin_model *model = NULL;
    int status = FIN_OK;
    FIN_TRY(test_mesh_strip(10.0, 1.0, 16, 1, &mesh));
    FIN_TRY(fin_model_create(mesh, &model));
    fin_material mat;
    memset(&mat, 0, sizeof mat);
    mat.model = FIN_MATERIAL_SVK;
    mat.mu = 1.2e6 / 2.0;
    mat.lambda = 0.0;
    FIN_TRY(fin_model_set_section(model, 0, 0.1, 0.0, 2, &mat));
    model->force = calloc(6 * model->n_nodes, sizeof *model->force);
    for (size_t a = 0; a < mesh->n_points; a++) {
        if (mesh->points[3 * a] < 1e-12)
            for (int k = 0; k < 6; k++)
                fin_model_fix(model, a, k, 0.0);
        if (mesh->points[3 * a] > 10.0 - 1e-12)
            model->force[6 * a + 2] = 0.5 * P;
    }
    FIN_TRY(fin_model_finalize(model));
    *out = model;
    *mesh_out = mesh;
    return FIN_OK;
cleanup:
    fin_model_destroy(&model);
    fin_mesh_destroy(&mesh);
    return status;
}

static void test_newton_quadratic_convergence(void)
{
    quiet();
    fin_mesh *mesh = NULL;
    fin_model *model = NULL;
    fin_newton_settings s;
    fin_newton_result r;
    TEST_OK(cantilever_model(1.0, &mesh, &model));
    fin_newton_settings_default(&s);
    s.initial_step = 1.0;
    s.keep_iterations = 1;
    s.residual_tolerance = 1e-9;
    s.line_search_tolerance = 0.0; /* plain Newton: the convergence rate is the tangent's */
    TEST_OK(fin_newton_solve(model, &s, &r));
    TEST_CHECK(r.n_steps == 1, "one step expected, got %zu", r.n_steps);
    for (size_t k = 0; getenv("FINESSE_TEST_VERBOSE") && k < r.n_iterations_recorded; k++)
        printf("iteration %d: |R| %.3e eta %.3g\n", r.iterations[k].iteration, r.iterations[k].residual, r.iterations[k].eta);
    /* Quadratic convergence: the exponent p = log(r_{k+1}/r_k) / log(r_k/r_{k-1})
     * on the last triple whose r_{k+1} is still 100 x above the round-off floor
     * (the final residual) must be >= 1.8 (2 for exact Newton; a wrong
     * tangent gives ~1). */
    size_t ni = r.n_iterations_recorded;
    double floor_r = r.iterations[ni - 1].residual, p = 0.0;
    int checked = 0;
    for (size_t k = 2; k < ni; k++) {
        double a = r.iterations[k - 2].residual, b = r.iterations[k - 1].residual,
               c = r.iterations[k].residual;
        if (c > 100.0 * floor_r && b < a) {
            p = log(c / b) / log(b / a);
            checked = 1;
        }
    }
    TEST_CHECK(checked, "no iteration in the asymptotic range (%zu iterations)", ni);
    TEST_CHECK(p >= 1.8, "convergence exponent %.2f", p);
    fin_newton_result_free(&r);
    fin_model_destroy(&model);
    fin_mesh_destroy(&mesh);
}

static void test_newton_prescribed_stretch(void)
{
    quiet();
    /* Uniaxial stretch of a strip, SVK nu = 0, end displaced by 2 mm (20 %):
     * homogeneous, so every node at x moves by 0.2 x exactly. */
    fin_mesh *mesh = NULL;
    fin_model *model = NULL;
    fin_newton_settings s;
    fin_newton_result r;
    TEST_OK(test_mesh_strip(10.0, 1.0, 5, 2, &mesh));
    TEST_OK(fin_model_create(mesh, &model));
    fin_material mat;
    memset(&mat, 0, sizeof mat);
    mat.model = FIN_MATERIAL_SVK;
    mat.mu = 500.0;
    TEST_OK(fin_model_set_section(model, 0, 0.1, 0.0, 2, &mat));
    for (size_t a = 0; a < mesh->n_points; a++) {
        double x = mesh->points[3 * a], y = mesh->points[3 * a + 1];
        if (x < 1e-12 || x > 10 - 1e-12) {
            fin_model_fix(model, a, 0, x > 1 ? 2.0 : 0.0);
            fin_model_fix(model, a, 2, 0.0);
        }
        if (x < 1e-12 && y < 1e-12)
            fin_model_fix(model, a, 1, 0.0);
    }
    TEST_OK(fin_model_finalize(model));
    fin_newton_settings_default(&s);
    TEST_OK(fin_newton_solve(model, &s, &r));
    double err = 0.0;
    for (size_t a = 0; a < mesh->n_points; a++)
        err = fmax(err, fabs(model->state[6 * a] - 0.2 * mesh->points[3 * a]));
    TEST_CHECK(err <= 1e-9, "homogeneous stretch: max error %.3g mm", err);
    fin_newton_result_free(&r);
    fin_model_destroy(&model);
    fin_mesh_destroy(&mesh);
}

static void test_newton_clean_failure(void)
{
    quiet();
    /* Clamped neo-Hookean membrane: no equilibrium above P = pa/(mu H) ~ 1.88;
     * ask for P = 4 and expect a clean stop naming step, time and element. */
    fin_mesh *mesh = NULL;
    fin_model *model = NULL;
    fin_newton_settings s;
    fin_newton_result r;
    TEST_OK(test_mesh_disc(1.0, 2, 2, 0, &mesh));
    TEST_OK(fin_model_create(mesh, &model));
    fin_material mat = neo_hookean(1.0, 0.45);
    TEST_OK(fin_model_set_section(model, 0, 0.02, 0.0, 2, &mat));
    fin_array *rim = fin_mesh_point_array(mesh, "annulus");
    for (size_t a = 0; a < mesh->n_points; a++)
        if (rim->ints[a])
            for (int k = 0; k < 3; k++)
                fin_model_fix(model, a, k, 0.0);
    model->pressure = 4.0 * mat.mu * 0.02 / 1.0;
    TEST_OK(fin_model_finalize(model));
    fin_newton_settings_default(&s);
    s.min_step = 1e-3;
    s.max_iterations = 15;
    fin_log_capture(1);
    int status = fin_newton_solve(model, &s, &r);
    fin_log_capture(0);
    TEST_CHECK(status == FIN_ERR_CONVERGENCE, "expected a convergence failure, got %d", status);
    TEST_CHECK(strstr(fin_last_error(), "step ") && strstr(fin_last_error(), "time ") &&
                   strstr(fin_last_error(), "iteration ") && strstr(fin_last_error(), "element "),
               "message should name step, time, iteration, element: %s", fin_last_error());
    for (size_t i = 0; i < 6 * model->n_nodes; i++)
        TEST_CHECK(isfinite(model->state[i]), "state %zu not finite after failure", i);
    fin_clear_error();
    fin_newton_result_free(&r);
    fin_model_destroy(&model);
    fin_mesh_destroy(&mesh);
}

static void test_lee_sacks_homogeneous_sheet(void)
{
    /* Homogeneous uniaxial (lambda_2 free) and equibiaxial stretch of a
     * Lee-Sacks sheet (c0 0.1, c1 2, c2 0.3 MPa, k = 100 c0) built from shells:
     * the FE thickness stretch |d| must equal the plane-stress
     * sqrt(C33) of fin_material_evaluate_plane_stress, and the stored energy
     * W(C) times the volume, to 1e-8 (a homogeneous state is in the element
     * space: only the solver tolerances remain). */
    quiet();
    for (int mode = 0; mode < 2; mode++) {
        fin_mesh *mesh = NULL;
        fin_model *model = NULL;
        fin_newton_settings s;
        fin_newton_result r;
        TEST_OK(test_mesh_strip(2.0, 1.0, 3, 2, &mesh));
        mesh->points[3 * 5] += 0.1; /* distort an interior node */
        TEST_OK(fin_model_create(mesh, &model));
        fin_material mat;
        memset(&mat, 0, sizeof mat);
        mat.model = FIN_MATERIAL_LEE_SACKS;
        mat.c0 = 0.1, mat.c1 = 2.0, mat.c2 = 0.3, mat.k = 10.0;
        TEST_OK(fin_model_set_section(model, 0, 0.39, 0.0, 2, &mat));
        double l1 = 1.3, l2 = 1.3;
        if (mode == 0) {
            /* uniaxial: find l2 with S22 = 0 in plane stress (bisection) */
            double lo = 0.5, hi = 1.0;
            for (int it = 0; it < 100; it++) {
                double mid = 0.5 * (lo + hi), C2[3] = {l1 * l1, mid * mid, 0.0}, C33 = -1, S2[3];
                TEST_OK(fin_material_evaluate_plane_stress(&mat, C2, &C33, NULL, S2, NULL));
                if (S2[1] > 0.0)
                    hi = mid;
                else
                    lo = mid;
            }
            l2 = 0.5 * (lo + hi);
        }
        for (size_t a = 0; a < mesh->n_points; a++) {
            double x = mesh->points[3 * a], y = mesh->points[3 * a + 1];
            int boundary = x < 1e-12 || x > 2 - 1e-12 || y < 1e-12 || y > 1 - 1e-12;
            if (boundary) {
                fin_model_fix(model, a, 0, (l1 - 1) * x);
                fin_model_fix(model, a, 1, (l2 - 1) * y);
                fin_model_fix(model, a, 2, 0.0);
            }
        }
        TEST_OK(fin_model_finalize(model));
        fin_newton_settings_default(&s);
        s.residual_tolerance = 1e-12;
        TEST_OK(fin_newton_solve(model, &s, &r));
        double C2[3] = {l1 * l1, l2 * l2, 0.0}, C33 = -1, W, S2[3];
        TEST_OK(fin_material_evaluate_plane_stress(&mat, C2, &C33, &W, S2, NULL));
        double Pi;
        TEST_OK(fin_model_assemble(model, model->state, 1.0, NULL, 0, &Pi, NULL));
        for (size_t a = 0; a < mesh->n_points; a++) {
            const double *w = model->state + 6 * a + 3;
            double d = sqrt(w[0] * w[0] + w[1] * w[1] + (1 + w[2]) * (1 + w[2]));
            TEST_CLOSE(d, sqrt(C33), 0.0, 1e-8, "thickness stretch = plane-stress sqrt(C33)");
        }
        TEST_CLOSE(Pi, W * 2.0 * 0.39, 0.0, 1e-8, "stored energy = W(plane stress) x volume");
        fin_newton_result_free(&r);
        fin_model_destroy(&model);
        fin_mesh_destroy(&mesh);
    }
}

/* One unit-square quad, every translation prescribed: node (1, 1) moves by
 * (-m, -m) over the load, a dart when it passes the diagonal (s = 1 - m < 1/2).
 * For this planar quad det J = s + (s - 1)(xi + eta)/2 exactly (linear, corners 1, s,
 * 2s - 1, s), so at s = 0.45 the 2x2 Gauss points keep det J >= s + (s - 1) g =
 * 0.133 > 0 (g = 1/sqrt 3) while the corner at (1, 1) has 2s - 1 = -0.1: the element
 * evaluates, and only the fold check can refuse the state.  m = 0.4 (s = 0.6, every
 * corner positive) must converge; m = 0.55 converges by default (refuse_folded 0:
 * the strain output flags the cell) and with refuse_folded stops with the fold named. */
static int dart_run(double m, int refuse, char *message, size_t size)
{
    fin_mesh *mesh = NULL;
    fin_model *model = NULL;
    fin_newton_settings s;
    fin_newton_result r;
    int status = test_mesh_strip(1.0, 1.0, 1, 1, &mesh);
    if (!status)
        status = fin_model_create(mesh, &model);
    fin_material mat = neo_hookean(1.0, 0.3);
    if (!status)
        status = fin_model_set_section(model, 0, 0.05, 0.0, 2, &mat);
    for (size_t a = 0; !status && a < mesh->n_points; a++) {
        int corner = mesh->points[3 * a] > 0.5 && mesh->points[3 * a + 1] > 0.5;
        fin_model_fix(model, a, 0, corner ? -m : 0.0);
        fin_model_fix(model, a, 1, corner ? -m : 0.0);
        fin_model_fix(model, a, 2, 0.0);
    }
    if (!status)
        status = fin_model_finalize(model);
    fin_newton_settings_default(&s);
    s.min_step = 1e-3;
    s.refuse_folded = refuse;
    fin_log_capture(1);
    if (!status)
        status = fin_newton_solve(model, &s, &r);
    fin_log_capture(0);
    snprintf(message, size, "%s", status ? fin_last_error() : "");
    fin_clear_error();
    fin_newton_result_free(&r);
    fin_model_destroy(&model);
    fin_mesh_destroy(&mesh);
    return status;
}

static void test_newton_refuses_folded_quad(void)
{
    quiet();
    char message[2048];
    int status = dart_run(0.4, 1, message, sizeof message);
    TEST_CHECK(status == FIN_OK, "m = 0.4 (convex quad): %s", message);
    status = dart_run(0.55, 0, message, sizeof message);
    TEST_CHECK(status == FIN_OK, "m = 0.55 without refuse_folded: %s", message);
    status = dart_run(0.55, 1, message, sizeof message);
    TEST_CHECK(status == FIN_ERR_CONVERGENCE, "m = 0.55 (dart): status %d, expected a convergence failure",
               status);
    TEST_CHECK(strstr(message, "element 0 is folded") != NULL, "the fold is named: %s", message);
    if (getenv("TEST_NEWTON_PROBE"))
        fprintf(stderr, "%s\n", message);
}

TEST_MAIN(TEST(test_lee_sacks_homogeneous_sheet), TEST(test_newton_refuses_folded_quad), TEST(test_pressure_finite_differences), TEST(test_global_tangent_finite_differences),
          TEST(test_newton_quadratic_convergence), TEST(test_newton_prescribed_stretch),
          TEST(test_newton_clean_failure))
