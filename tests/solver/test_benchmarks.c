/* test_benchmarks.c: verification of the shell solver against published and
 * closed-form references (issue 5, "Verification").
 *
 *   - Sze, Liu & Lo (2004), Finite Elem. Anal. Des. 40:1551: 3.1 cantilever
 *     under end shear (16 x 1) and, with FINESSE_VERIFY=1, 3.3 slit annular
 *     plate (10 x 80); reference values transcribed from issue 5 (the full
 *     tables are in MBDyn's tests/plates/sze2004 reference data).
 *   - Cross-code check: pressurized flat disc (R 12, h 0.39, 13.3 kPa,
 *     neo-Hookean E 1 MPa nu 0.49, rim pinned) against FEBio 4.11's apex
 *     displacement -7.2719 mm (8064 quads) given in the issue; FEBio's nodes
 *     are on the top (loaded) face, so ours are too (node offset).  The same
 *     disc with Lee-Sacks tests the flat start (verify only).
 *   - Clamped circular membrane against an axisymmetric membrane ODE solved
 *     by shooting here (checked against the table).
 *   - make bench: the disc at 2016 and 8064 quads (FINESSE_BENCH=1).
 * Heavy cases run only with FINESSE_VERIFY=1 (make verify).
 */
#include "log.h"
#include "model.h"
#include "newton.h"
#include "test.h"

#include "mesh_gen.h"

#include <omp.h>
#include <stdlib.h>
#include <string.h>

static int verify_mode(void)
{
    const char *v = getenv("FINESSE_VERIFY");
    return v && *v && strcmp(v, "0") != 0;
}

static void quiet(void)
{
    if (!getenv("FINESSE_TEST_VERBOSE"))
        fin_log_set_verbosity(FIN_QUIET);
    else
        fin_log_set_verbosity(FIN_VERBOSE);
}

/* Sze 3.1: E 1.2e6, nu 0, L 10, b 1, h 0.1, end shear P (total). */
static int sze_cantilever(double P, double *minus_u, double *w, long *iterations)
{
    fin_mesh *mesh = NULL;
    fin_model *model = NULL;
    fin_newton_settings s;
    fin_newton_result r;
    int status = FIN_OK;
    memset(&r, 0, sizeof r);
    FIN_TRY(test_mesh_strip(10.0, 1.0, 16, 1, &mesh));
    FIN_TRY(fin_model_create(mesh, &model));
    fin_material mat;
    memset(&mat, 0, sizeof mat);
    mat.model = FIN_MATERIAL_SVK;
    mat.mu = 1.2e6 / 2.0;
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
    fin_newton_settings_default(&s);
    /* Plain Newton (backtracking only on failed evaluations): the energy line
     * search reaches the same solution but crawls (eta ~ 0.01) on this
     * bending-dominated problem: 145-307 iterations instead of 32-50. */
    s.line_search_tolerance = 0.0;
    FIN_TRY(fin_newton_solve(model, &s, &r));
    *minus_u = *w = 0.0;
    for (size_t a = 0; a < mesh->n_points; a++)
        if (mesh->points[3 * a] > 10.0 - 1e-12) {
            *minus_u -= 0.5 * model->state[6 * a];
            *w += 0.5 * model->state[6 * a + 2];
        }
    *iterations = r.total_iterations;
cleanup:
    fin_newton_result_free(&r);
    fin_model_destroy(&model);
    fin_mesh_destroy(&mesh);
    return status;
}

static void test_sze_cantilever_end_shear(void)
{
    quiet();
    /* (P/Pmax, -u, w) at the tip, Pmax = 4 (Sze et al. 2004, Table for 3.1). */
    const double ref[3][3] = {{0.25, 0.563, 3.015}, {0.5, 1.604, 4.933}, {1.0, 3.286, 6.698}};
    for (int i = 0; i < 3; i++) {
        double mu, w;
        long its;
        TEST_OK(sze_cantilever(4.0 * ref[i][0], &mu, &w, &its));
        if (getenv("FINESSE_TEST_VERBOSE"))
            printf("sze 3.1 P/Pmax %.2f: -u %.4f (ref %.3f)  w %.4f (ref %.3f)  %ld iterations\n",
                   ref[i][0], mu, ref[i][1], w, ref[i][2], its);
        /* Issue 5: within 2 % of the reference (itself a converged S4R solution; the
         * 16 x 1 mesh's discretization error is part of the comparison). */
        TEST_CLOSE(mu, ref[i][1], 0.0, 0.02, "Sze 3.1 tip -u within 2 %");
        TEST_CLOSE(w, ref[i][2], 0.0, 0.02, "Sze 3.1 tip w within 2 %");
    }
}

/* FEBio disc: returns the apex displacement of the nodal (top) surface. */
static int febio_disc_material(int n, int m, int lee_sacks, double *apex, fin_newton_result *r)
{
    fin_mesh *mesh = NULL;
    fin_model *model = NULL;
    fin_newton_settings s;
    int status = FIN_OK;
    FIN_TRY(test_mesh_disc(12.0, n, m, 1, &mesh)); /* normal -z: pressure pushes down */
    FIN_TRY(fin_model_create(mesh, &model));
    fin_material mat;
    memset(&mat, 0, sizeof mat);
    mat.model = FIN_MATERIAL_NEO_HOOKEAN;
    double E = 1.0, nu = 0.49;
    mat.mu = E / (2 * (1 + nu));
    mat.lambda = E * nu / ((1 + nu) * (1 - 2 * nu));
    if (lee_sacks) { /* issue 5's balloon values; k = 100 c0 (the config default) */
        mat.model = FIN_MATERIAL_LEE_SACKS;
        mat.c0 = 0.1, mat.c1 = 2.0, mat.c2 = 0.3, mat.k = 100 * 0.1;
    }
    /* Nodes on the top face = the face opposite the director (-z): offset -1. */
    FIN_TRY(fin_model_set_section(model, 0, 0.39, -1.0, 2, &mat));
    fin_array *rim = fin_mesh_point_array(mesh, "annulus");
    for (size_t a = 0; a < mesh->n_points; a++)
        if (rim->ints[a])
            for (int k = 0; k < 3; k++)
                fin_model_fix(model, a, k, 0.0);
    model->pressure = 0.0133;
    FIN_TRY(fin_model_finalize(model));
    fin_newton_settings_default(&s);
    /* finesse-forward's default cap on one update ([solver] max_increment 1 mm);
     * FINESSE_DISC_NO_CAP=1 measures without it */
    s.max_increment = getenv("FINESSE_DISC_NO_CAP") ? 0.0 : 1.0;
    FIN_TRY(fin_newton_solve(model, &s, r));
    size_t centre = (size_t)(n / 2) * (size_t)(n + 1) + (size_t)(n / 2);
    *apex = model->state[6 * centre + 2];
cleanup:
    fin_model_destroy(&model);
    fin_mesh_destroy(&mesh);
    return status;
}

static int febio_disc(int n, int m, double *apex, fin_newton_result *r)
{
    return febio_disc_material(n, m, 0, apex, r);
}

/* Flat start with Lee-Sacks (issue 5, "stability"): the flat disc has only
 * bending stiffness in the first iteration; the energy line search (which also
 * backtracks from inverted elements) and the load-step cuts carry it.  No
 * published value: the check is a converged, finite, downward apex. */
static void test_febio_disc_lee_sacks(void)
{
    if (!verify_mode()) {
        test_skip("Lee-Sacks disc: make verify (FINESSE_VERIFY=1)");
        return;
    }
    quiet();
    double apex;
    fin_newton_result r;
    TEST_OK(febio_disc_material(8, 5, 1, &apex, &r));
    if (getenv("FINESSE_TEST_VERBOSE"))
        printf("Lee-Sacks disc 224 quads: apex %.5f mm, %zu steps, %ld iterations, %ld failed attempts\n",
               apex, r.n_steps, r.total_iterations, r.failed_attempts);
    fin_newton_result_free(&r);
    TEST_CHECK(isfinite(apex) && apex < -1.0 && apex > -12.0, "Lee-Sacks disc apex %g mm", apex);
}

static void test_febio_disc(void)
{
    quiet();
    int n = 8, m = 5; /* 224 quads: the fast check */
    double tol = 0.03;
    const char *why = "224-quad disc: discretization error (2016 quads: 0.26 %) within 3 %";
    if (verify_mode()) {
        n = 24, m = 15; /* 2016 quads, as FEBio's first mesh */
        tol = 0.005;
        why = "FEBio disc apex within 0.5 % (issue 5)";
    }
    if (getenv("FINESSE_DISC_8064"))
        n = 48, m = 30; /* the converged mesh of the verification table */
    double apex;
    fin_newton_result r;
    double t0 = omp_get_wtime();
    TEST_OK(febio_disc(n, m, &apex, &r));
    if (getenv("FINESSE_TEST_VERBOSE"))
        printf("disc %d quads: apex %.5f mm, %zu steps, %ld iterations, %.3f s (assembly %.3f, factor %.3f, solve %.3f; %ld symbolic, last %s)\n",
               n * n + 4 * n * m, apex, r.n_steps, r.total_iterations, omp_get_wtime() - t0,
               r.seconds_assembly, r.solver.seconds_factor + r.solver.seconds_symbolic, r.solver.seconds_solve, r.solver.symbolic_analyses, r.solver.last_method);
    fin_newton_result_free(&r);
    /* FEBio 4.11, 8064 quads: -7.2719 mm; issue 5 asks for 0.5 % on a converged mesh. */
    TEST_CLOSE(apex, -7.272, 0.0, tol, why);
}


/* --- clamped circular membrane: axisymmetric membrane ODE by shooting -------
 * Incompressible neo-Hookean membrane (Adkins & Rivlin 1952; Yang & Feng 1970,
 * J. Appl. Mech. 37:1002), reference radius a = 1, mu = 1, H = 1, p = P.
 * Along the reference radius R: stretches l1 (meridional), l2 = r/R (hoop),
 * meridian angle phi (dz/ds = -sin phi), W = (l1^2 + l2^2 + l1^-2 l2^-2 - 3)/2.
 *   l2' = (l1 cos phi - l2) / R
 *   l1' = (W2 cos phi - W1 - R W12 l2') / (R W11)      (meridional equilibrium)
 *   phi' = (P l1 l2 - W2 sin phi / R) / W1              (normal equilibrium)
 *   z'  = -l1 sin phi (height h = z(0) - z(a))
 * from the pole (equibiaxial l1 = l2 = lp, phi ~ P lp^2 / (2 W1) R), RK4;
 * W1 = dW/dl1, W2 = dW/dl2 of the membrane law below;
 * P is found by bisection so that l2(a) = 1 (the rim stays put). */
/* Membrane law: incompressible neo-Hookean (lambda_over_mu = 0), or FEBio's
 * compressible neo-Hookean in plane stress, W = mu/2 (I1 - 3) - mu ln J +
 * lambda/2 (ln J)^2 with l3 from dW/dl3 = 0: mu (l3^2 - 1) + lambda ln J = 0
 * (Newton).  Units mu = 1.  W1 = dW/dl1 (l3 stationary, so the partial is the
 * total derivative); W11, W12 by central differences of W1 (step 1e-6). */
static double membrane_lambda_over_mu = 0.0;

static double membrane_l3(double l1, double l2)
{
    double lam = membrane_lambda_over_mu, l3 = 1.0 / (l1 * l2);
    if (lam == 0.0)
        return l3;
    for (int it = 0; it < 50; it++) {
        double f = l3 * l3 - 1.0 + lam * log(l1 * l2 * l3), df = 2 * l3 + lam / l3;
        double d = f / df;
        l3 -= d;
        if (fabs(d) < 1e-15 * l3)
            break;
    }
    return l3;
}

static void membrane_W(double l1, double l2, double *W1, double *W2)
{
    double lam = membrane_lambda_over_mu;
    if (lam == 0.0) {
        *W1 = l1 - pow(l1, -3) * pow(l2, -2);
        *W2 = l2 - pow(l1, -2) * pow(l2, -3);
        return;
    }
    double lnJ = log(l1 * l2 * membrane_l3(l1, l2));
    *W1 = l1 - 1.0 / l1 + lam * lnJ / l1;
    *W2 = l2 - 1.0 / l2 + lam * lnJ / l2;
}

static void membrane_rhs(double P, double R, const double y[4], double dy[4])
{
    double l1 = y[0], l2 = y[1], phi = y[2], W1, W2, a, b, c, d, W11, W12;
    const double h = 1e-6;
    membrane_W(l1, l2, &W1, &W2);
    if (membrane_lambda_over_mu == 0.0) {
        W11 = 1 + 3 * pow(l1, -4) * pow(l2, -2);
        W12 = 2 * pow(l1, -3) * pow(l2, -3);
    } else {
        membrane_W(l1 + h, l2, &a, &b);
        membrane_W(l1 - h, l2, &c, &d);
        W11 = (a - c) / (2 * h);
        membrane_W(l1, l2 + h, &a, &b);
        membrane_W(l1, l2 - h, &c, &d);
        W12 = (a - c) / (2 * h);
    }
    double dl2 = (l1 * cos(phi) - l2) / R;
    dy[1] = dl2;
    dy[0] = (W2 * cos(phi) - W1 - R * W12 * dl2) / (R * W11);
    dy[2] = (P * l1 * l2 - W2 * sin(phi) / R) / W1;
    dy[3] = l1 * sin(phi);
}

/* Integrate from the pole to R = 1; returns l2(1) - 1 and the height. */
static double membrane_shoot(double lp, double P, double *height)
{
    int n = 4000;
    double R0 = 1e-5, y[4], k1[4], k2[4], k3[4], k4[4], t[4];
    double W1, W2;
    membrane_W(lp, lp, &W1, &W2);
    y[0] = y[1] = lp;
    y[2] = P * lp * lp / (2 * W1) * R0;
    y[3] = 0.0;
    double h = (1.0 - R0) / n;
    for (int i = 0; i < n; i++) {
        double R = R0 + i * h;
        membrane_rhs(P, R, y, k1);
        for (int j = 0; j < 4; j++) t[j] = y[j] + 0.5 * h * k1[j];
        membrane_rhs(P, R + 0.5 * h, t, k2);
        for (int j = 0; j < 4; j++) t[j] = y[j] + 0.5 * h * k2[j];
        membrane_rhs(P, R + 0.5 * h, t, k3);
        for (int j = 0; j < 4; j++) t[j] = y[j] + h * k3[j];
        membrane_rhs(P, R + h, t, k4);
        for (int j = 0; j < 4; j++) y[j] += h / 6 * (k1[j] + 2 * k2[j] + 2 * k3[j] + k4[j]);
        if (!isfinite(y[0]) || y[0] <= 0.05 || y[1] <= 0.05 || y[0] > 50.0) {
            *height = NAN;
            return -1.0; /* collapsed: P too large for this pole stretch */
        }
    }
    *height = y[3];
    return y[1] - 1.0;
}

/* P and h/a for pole stretch lp: bisection on P (l2(1) - 1 decreases with P). */
static double membrane_pressure(double lp, double *height)
{
    double lo = 1e-6, hi = 4.0, h = NAN;
    for (int it = 0; it < 80; it++) {
        double mid = 0.5 * (lo + hi);
        double f = membrane_shoot(lp, mid, &h);
        if (f > 0.0)
            lo = mid;
        else
            hi = mid;
    }
    membrane_shoot(lp, 0.5 * (lo + hi), height);
    return 0.5 * (lo + hi);
}

static void test_membrane_ode_reference(void)
{
    /* The table of issue 5 (computed for us independently): (lp, P, h/a). */
    const double ref[3][3] = {{1.10, 0.52778, 0.3835}, {1.50, 1.64358, 0.7988}, {2.00, 1.86956, 1.0831}};
    for (int i = 0; i < 3; i++) {
        double h, P = membrane_pressure(ref[i][0], &h);
        if (getenv("FINESSE_TEST_VERBOSE"))
            printf("membrane ODE lp %.2f: P %.5f (ref %.5f) h/a %.4f (ref %.4f)\n", ref[i][0], P,
                   ref[i][1], h, ref[i][2]);
        /* Table given to 5-6 digits; RK4 with 4000 steps is far more accurate. */
        TEST_CLOSE(P, ref[i][1], 0.0, 2e-4, "shooting reproduces the issue's P");
        TEST_CLOSE(h, ref[i][2], 0.0, 5e-4, "shooting reproduces the issue's h/a");
    }
}

typedef struct stop_record {
    size_t node;
    const double *stops; /* record only at these times (in order) */
    int n_stops;
    int n;
    double times[8], values[8];
} stop_record;

static int record_apex(void *context, const fin_model *model, double time)
{
    stop_record *r = context;
    if (r->n < 8 && (r->n_stops == 0 || fabs(time - r->stops[r->n]) < 1e-9)) {
        r->times[r->n] = time;
        r->values[r->n++] = model->state[6 * r->node + 2];
    }
    return 0;
}

static void test_clamped_membrane(void)
{
    quiet();
    /* Thin disc a = 1, H = 0.01 (a/H = 100), neo-Hookean nu = 0.49, rim pinned,
     * mid-surface nodes; apex height vs P = pa/(mu H) against the same ODE with
     * the compressible plane-stress law (lambda/mu = 2 nu/(1 - 2 nu) = 49).  The
     * flat start does not converge for nu >= 0.499 at this slenderness (see
     * docs/readme/forward.md), hence not the incompressible table itself. */
    fin_mesh *mesh = NULL;
    fin_model *model = NULL;
    fin_newton_settings s;
    fin_newton_result r;
    int n = 8, m = 6;
    if (verify_mode())
        n = 24, m = 18; /* 2304 quads; 1024 quads: -0.08, -0.59, -1.02 % */
    TEST_OK(test_mesh_disc(1.0, n, m, 0, &mesh));
    TEST_OK(fin_model_create(mesh, &model));
    fin_material mat;
    memset(&mat, 0, sizeof mat);
    mat.model = FIN_MATERIAL_NEO_HOOKEAN;
    double nu = 0.49, H = 0.01;
    mat.mu = 1.0;
    mat.lambda = 2.0 * nu / (1.0 - 2.0 * nu);
    TEST_OK(fin_model_set_section(model, 0, H, 0.0, 2, &mat));
    fin_array *rim = fin_mesh_point_array(mesh, "annulus");
    for (size_t a = 0; a < mesh->n_points; a++)
        if (rim->ints[a])
            for (int k = 0; k < 3; k++)
                fin_model_fix(model, a, k, 0.0);
    double lp[3] = {1.10, 1.50, 1.65}, P[3], h[3], Pmax = 0.0;
    /* make test: the first level on 256 quads; make verify: all three on 2304
     * (256 quads are 2 % off at lp = 1.5, 1024 quads 0.6 %: discretization). */
    int levels = verify_mode() ? 3 : 1;
    membrane_lambda_over_mu = mat.lambda / mat.mu;
    for (int i = 0; i < levels; i++) {
        P[i] = membrane_pressure(lp[i], &h[i]);
        Pmax = fmax(Pmax, P[i]);
    }
    membrane_lambda_over_mu = 0.0;
    model->pressure = Pmax * mat.mu * H / 1.0;
    TEST_OK(fin_model_finalize(model));
    fin_newton_settings_default(&s);
    double stops[3] = {P[0] / Pmax, levels > 1 ? P[1] / Pmax : 1.0, 1.0};
    stop_record rec = {(size_t)(n / 2) * (size_t)(n + 1) + (size_t)(n / 2), stops, levels, 0, {0}, {0}};
    s.stops = stops;
    s.n_stops = levels;

    s.on_step = record_apex;
    s.context = &rec;
    TEST_OK(fin_newton_solve(model, &s, &r));
    for (int i = 0; i < levels; i++) {
        double got = NAN;
        for (int k = 0; k < rec.n; k++)
            if (fabs(rec.times[k] - stops[i]) < 1e-9)
                got = rec.values[k];
        if (getenv("FINESSE_TEST_VERBOSE"))
            printf("clamped membrane %d quads: P %.5f  h/a FE %.5f  ODE %.5f  (%.2f %%)\n",
                   n * n + 4 * n * m, P[i], got, h[i], 100 * (got - h[i]) / h[i]);
        /* Issue 5: within 1 % for a thin shell (a/H = 100: bending adds ~ (H/a)^2;
         * the rest is discretization, see the verification table). */
        TEST_CLOSE(got, h[i], 0.0, 0.01, "clamped membrane apex height within 1 % of the ODE");
    }
    fin_newton_result_free(&r);
    fin_model_destroy(&model);
    fin_mesh_destroy(&mesh);
}


/* --- make bench: the FEBio disc at 2016 and 8064 quads, median of 5 runs ---- */
static int compare_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static void test_bench_disc(void)
{
    if (!getenv("FINESSE_BENCH")) {
        test_skip("benchmark: run with FINESSE_BENCH=1 (make bench)");
        return;
    }
    quiet();
    int runs = getenv("FINESSE_BENCH_RUNS") ? atoi(getenv("FINESSE_BENCH_RUNS")) : 5;
    if (runs < 1 || runs > 50)
        runs = 5;
    const int sizes[2][2] = {{24, 15}, {48, 30}};
    int n_sizes = getenv("FINESSE_BENCH_SMALL") ? 1 : 2;
    printf("forward disc benchmark (R 12 mm, h 0.39 mm, 13.3 kPa, neo-Hookean E 1 MPa nu 0.49), median of %d\n", runs);
    printf("%7s %9s %9s %6s %6s %8s %8s %8s %8s %6s\n", "quads", "apex_mm", "wall_s", "steps", "iters",
           "factor", "asm_s", "fact_s", "solve_s", "la_%");
    for (int k = 0; k < n_sizes; k++) {
        double wall[50], asmb[50], fact[50], solv[50], apex = 0.0;
        long steps = 0, its = 0, facts = 0;
        for (int i = 0; i < runs; i++) {
            fin_newton_result r;
            double t0 = omp_get_wtime();
            TEST_OK(febio_disc(sizes[k][0], sizes[k][1], &apex, &r));
            wall[i] = omp_get_wtime() - t0;
            asmb[i] = r.seconds_assembly;
            fact[i] = r.solver.seconds_factor + r.solver.seconds_symbolic;
            solv[i] = r.solver.seconds_solve;
            steps = (long)r.n_steps, its = r.total_iterations, facts = r.solver.factorizations;
            fin_newton_result_free(&r);
        }
        qsort(wall, (size_t)runs, sizeof *wall, compare_double);
        qsort(asmb, (size_t)runs, sizeof *asmb, compare_double);
        qsort(fact, (size_t)runs, sizeof *fact, compare_double);
        qsort(solv, (size_t)runs, sizeof *solv, compare_double);
        int h = runs / 2;
        int n = sizes[k][0], m = sizes[k][1];
        printf("%7d %9.4f %9.3f %6ld %6ld %8ld %8.3f %8.3f %8.3f %6.1f\n", n * n + 4 * n * m, apex,
               wall[h], steps, its, facts, asmb[h], fact[h], solv[h],
               100.0 * (fact[h] + solv[h]) / wall[h]);
    }
}

/* Sze 3.3: slit annular plate, Ri 6, Ro 10, h 0.03, E 21e6, nu 0, clamped at
 * theta = 0, lifting line force P (per unit length, Pmax 0.8) on the slit edge
 * theta = 2 pi; mesh 10 (radial) x 80.  Reference (W_A at Ri, W_B at Ro):
 * 0.5 Pmax (10.468, 13.768), 1.0 Pmax (13.891, 17.528) (Sze et al. 2004). */
typedef struct slit_record {
    size_t a, b;
    int n;
    double wa[2], wb[2];
} slit_record;

static int record_slit(void *context, const fin_model *model, double time)
{
    slit_record *r = context;
    if (r->n < 2 && fabs(time - 0.5 * (r->n + 1)) < 1e-9) {
        r->wa[r->n] = model->state[6 * r->a + 2];
        r->wb[r->n] = model->state[6 * r->b + 2];
        r->n++;
    }
    return 0;
}

static void test_sze_slit_annular_plate(void)
{
    if (!verify_mode()) {
        test_skip("Sze 3.3 slit annular plate: make verify (FINESSE_VERIFY=1)");
        return;
    }
    quiet();
    const double Ri = 6.0, Ro = 10.0, P = 0.8;
    const int nt = 80, nr = 10;
    fin_mesh *mesh = NULL;
    fin_model *model = NULL;
    fin_newton_settings s;
    fin_newton_result r;
    TEST_OK(test_mesh_strip(1.0, 1.0, nt, nr, &mesh));
    for (size_t a = 0; a < mesh->n_points; a++) {
        double th = 2.0 * M_PI * mesh->points[3 * a], rr = Ri + (Ro - Ri) * mesh->points[3 * a + 1];
        mesh->points[3 * a] = rr * cos(th);
        mesh->points[3 * a + 1] = rr * sin(th);
    }
    TEST_OK(fin_model_create(mesh, &model));
    fin_material mat;
    memset(&mat, 0, sizeof mat);
    mat.model = FIN_MATERIAL_SVK;
    mat.mu = 21e6 / 2.0;
    TEST_OK(fin_model_set_section(model, 0, 0.03, 0.0, 2, &mat));
    model->force = calloc(6 * model->n_nodes, sizeof *model->force);
    slit_record rec;
    memset(&rec, 0, sizeof rec);
    for (int i = 0; i <= nt; i++)
        for (int j = 0; j <= nr; j++) {
            size_t a = (size_t)i * (size_t)(nr + 1) + (size_t)j;
            if (i == 0)
                for (int k = 0; k < 6; k++)
                    fin_model_fix(model, a, k, 0.0);
            if (i == nt) {
                double w = (Ro - Ri) / nr * ((j == 0 || j == nr) ? 0.5 : 1.0);
                model->force[6 * a + 2] = P * w;
                if (j == 0)
                    rec.a = a;
                if (j == nr)
                    rec.b = a;
            }
        }
    TEST_OK(fin_model_finalize(model));
    fin_newton_settings_default(&s);
    s.line_search_tolerance = 0.0; /* bending-dominated: plain Newton (see above) */
    double stops[2] = {0.5, 1.0};
    s.stops = stops;
    s.n_stops = 2;
    s.on_step = record_slit;
    s.context = &rec;
    s.initial_step = 0.02;
    s.max_step = 0.05;
    TEST_OK(fin_newton_solve(model, &s, &r));
    const double ref[2][2] = {{10.468, 13.768}, {13.891, 17.528}};
    TEST_CHECK(rec.n == 2, "recorded %d of 2 load levels", rec.n);
    for (int i = 0; i < 2; i++) {
        if (getenv("FINESSE_TEST_VERBOSE"))
            printf("sze 3.3 P/Pmax %.1f: W_A %.4f (ref %.3f)  W_B %.4f (ref %.3f)\n", stops[i],
                   rec.wa[i], ref[i][0], rec.wb[i], ref[i][1]);
        TEST_CLOSE(rec.wa[i], ref[i][0], 0.0, 0.02, "Sze 3.3 W_A within 2 %");
        TEST_CLOSE(rec.wb[i], ref[i][1], 0.0, 0.02, "Sze 3.3 W_B within 2 %");
    }
    fin_newton_result_free(&r);
    fin_model_destroy(&model);
    fin_mesh_destroy(&mesh);
}

TEST_MAIN(TEST(test_sze_slit_annular_plate), TEST(test_bench_disc), TEST(test_febio_disc_lee_sacks), TEST(test_membrane_ode_reference), TEST(test_clamped_membrane), TEST(test_sze_cantilever_end_shear), TEST(test_febio_disc))
