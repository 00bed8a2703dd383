/* test_sze.c: Sze, Liu & Lo (2004) geometric-nonlinear shell benchmarks 3.2
 * and 3.5 (issue 5, verification 6; 3.1 and 3.3 are in test_benchmarks.c).
 *
 * K.Y. Sze, X.H. Liu, S.H. Lo, "Popular benchmark problems for geometric
 * nonlinear analysis of shells", Finite Elem. Anal. Des. 40 (2004) 1551-1569.
 * The reference tables are transcribed from the public MBDyn repository
 * (github.com/zanoni-mbdyn/MBDyn, tests/plates/sze2004/sze32/sze32_ref.dat and
 * sze35/sze35_ref.dat, which copy the paper's tables; the octant layout and
 * the points A, B, C follow sze35/sze35.awk and sze35.sh there).
 *
 *   - 3.2 cantilever under an end moment, rolled into a full circle: L 12,
 *     b 1, h 0.1, E 1.2e6, nu 0, M up to Mmax = 50 pi / 3 (= 2 pi EI / L).
 *     Exact (elastica): -u = L - sin(kL)/k, w = (1 - cos kL)/k, k = M/EI.
 *     The moment follows the end section: it acts on the end nodes'
 *     directors as the generalized force conjugate to the section's rotation
 *     in the bending plane (x, z),
 *         phi(d) = atan2(-d_x, d_z),  external work  M_a phi(d_a),
 *         f_a = M_a dphi/dd = M_a (-d_z, 0, d_x) / r^2,  r^2 = d_x^2 + d_z^2,
 *     with its (symmetric) stiffness -M_a d2phi/dd2 (a model hook).  For a
 *     unit director this is the virtual work of a follower traction varying
 *     linearly through the thickness, sigma = 6 m zeta / h^2 along e =
 *     d(d)/dphi (the section's current normal) on the end face (m = M / b):
 *     with x = x_n + zeta h/2 d its work is m e . delta d per unit width,
 *     = M delta phi.  The hook's tangent is
 *     checked against central differences of its residual.  make test: Sze's
 *     16 x 1 mesh to a half circle (M/Mmax 0.25, 0.5); make verify: 64 x 1 to
 *     the full circle, all 20 levels of the table (see the test for why).
 *   - 3.5 pull-out of an open-ended cylinder: R 4.953, L 10.35, h 0.094,
 *     E 10.5e6, nu 0.3125, two opposite radial forces P (Pmax 40000) at mid
 *     length; octant (24 axial x 36 circumferential) with symmetry
 *     conditions, P/4 at the octant's load point A.  Reference (w_A, -u_B,
 *     -u_C) at the paper's 23 load levels.  Load control passes the
 *     snap-through (between 0.5 and 0.525 Pmax) in one step (make verify only).
 */
#include "log.h"
#include "model.h"
#include "newton.h"
#include "test.h"

#include "mesh_gen.h"

#include <stdlib.h>
#include <string.h>

static int verify_mode(void)
{
    const char *v = getenv("FINESSE_VERIFY");
    return v && *v && strcmp(v, "0") != 0;
}

static int verbose(void)
{
    return getenv("FINESSE_TEST_VERBOSE") != NULL;
}

static void quiet(void)
{
    fin_log_set_verbosity(verbose() ? FIN_VERBOSE : FIN_QUIET);
}

/* --- 3.2: follower end moment as a model hook ------------------------------ */

#define END_MOMENT_MAX_NODES 8

typedef struct end_moment {
    int n;                              /* loaded nodes */
    size_t nodes[END_MOMENT_MAX_NODES]; /* node indices */
    double moment[END_MOMENT_MAX_NODES];/* share of the moment at load factor 1 (N mm) */
} end_moment;

/* phi(d) = atan2(-d_x, d_z): gradient g (x, z components) and Hessian H
 * (xx, xz, zz).  phi jumps by 2 pi across d_z < 0, d_x = 0, but only its
 * derivatives enter (the hook adds no energy), and they are smooth there. */
static void rotation_derivatives(const double d[3], double g[2], double H[3])
{
    double dx = d[0], dz = d[2], r2 = dx * dx + dz * dz, r4 = r2 * r2;
    g[0] = -dz / r2;                 /* dphi/dd_x */
    g[1] = dx / r2;                  /* dphi/dd_z */
    H[0] = 2.0 * dx * dz / r4;       /* d2phi/dd_x2 */
    H[1] = (dz * dz - dx * dx) / r4; /* d2phi/dd_x dd_z */
    H[2] = -2.0 * dx * dz / r4;      /* d2phi/dd_z2 */
}

/* The hook: external director forces time * M_a dphi/dd (time: the load factor). */
static int end_moment_assemble(void *context, const fin_model *model, const double *state,
                               double time, double *R, int tangent)
{
    const end_moment *em = context;
    for (int k = 0; k < em->n; k++) {
        size_t a = em->nodes[k];
        double d[3], g[2], H[3], m = time * em->moment[k];
        for (int c = 0; c < 3; c++)
            d[c] = model->D[3 * a + c] + state[6 * a + 3 + c];
        if (!(d[0] * d[0] + d[2] * d[2] > 0.0))
            return fin_error(FIN_ERR_NUMERIC, "end moment: director of node %zu vanishes", a);
        rotation_derivatives(d, g, H);
        int64_t eq[2] = {model->eq[6 * a + 3], model->eq[6 * a + 5]};
        if (R)
            for (int c = 0; c < 2; c++)
                if (eq[c] >= 0)
                    R[eq[c]] -= m * g[c]; /* R = f_int - f_ext */
        if (tangent) {
            double K[4] = {-m * H[0], -m * H[1], -m * H[1], -m * H[2]};
            int st = fin_sparse_add(model->K, 2, eq, K);
            if (st != FIN_OK)
                return st;
        }
    }
    return FIN_OK;
}

/* Sze 3.2 model: nx x 1 strip, clamped at x = 0, moment at x = L. */
static int cantilever_moment_model(int nx, double moment, fin_mesh **mesh_out, fin_model **model_out,
                                   end_moment *em)
{
    const double L = 12.0, b = 1.0, h = 0.1;
    fin_mesh *mesh = NULL;
    fin_model *model = NULL;
    int status = FIN_OK;
    FIN_TRY(test_mesh_strip(L, b, nx, 1, &mesh));
    FIN_TRY(fin_model_create(mesh, &model));
    fin_material mat;
    memset(&mat, 0, sizeof mat);
    mat.model = FIN_MATERIAL_SVK;
    mat.mu = 1.2e6 / 2.0; /* nu = 0: lambda = 0 */
    FIN_TRY(fin_model_set_section(model, 0, h, 0.0, 2, &mat));
    memset(em, 0, sizeof *em);
    for (size_t a = 0; a < mesh->n_points; a++) {
        if (mesh->points[3 * a] < 1e-12)
            for (int k = 0; k < 6; k++)
                fin_model_fix(model, a, k, 0.0);
        if (mesh->points[3 * a] > L - 1e-12) {
            if (em->n == END_MOMENT_MAX_NODES) {
                status = fin_error(FIN_ERR_INTERNAL, "end moment: more than %d end nodes",
                                   END_MOMENT_MAX_NODES);
                goto cleanup;
            }
            em->nodes[em->n] = a;
            em->moment[em->n++] = 0.5 * moment; /* one element across: half each */
        }
    }
    FIN_TRY(fin_model_add_hook(model, end_moment_assemble, em, 0));
    FIN_TRY(fin_model_finalize(model));
cleanup:
    if (status != FIN_OK) {
        fin_model_destroy(&model);
        fin_mesh_destroy(&mesh);
    }
    *mesh_out = mesh;
    *model_out = model;
    return status;
}

static void test_end_moment_tangent(void)
{
    quiet();
    fin_mesh *mesh = NULL;
    fin_model *model = NULL;
    end_moment em;
    TEST_OK(cantilever_moment_model(16, 50.0 * M_PI / 3.0, &mesh, &model, &em));
    size_t nd = 6 * model->n_nodes, ne = model->n_eq;
    double *state = calloc(nd, sizeof *state), *R0 = calloc(ne, sizeof *R0);
    double *Rp = calloc(ne, sizeof *Rp), *Rm = calloc(ne, sizeof *Rm);
    double *e = calloc(ne, sizeof *e), *col = calloc(ne, sizeof *col);
    TEST_CHECK(state && R0 && Rp && Rm && e && col, "out of memory");
    /* random director updates at the end nodes: rotations of up to ~ 3 rad and
     * stretches, so that both quadrants of atan2 and |d| != 1 are exercised */
    uint64_t seed = 32;
    for (int k = 0; k < em.n; k++)
        for (int c = 0; c < 3; c++)
            state[6 * em.nodes[k] + 3 + c] = 2.0 * test_uniform(&seed) - 1.0;
    state[6 * em.nodes[0] + 3] = -1.7; /* d = (-1.7, ., 1 + w_z): phi beyond pi / 2 */
    state[6 * em.nodes[0] + 5] = -1.4;
    const double lambda = 0.7, hstep = 1e-6;
    fin_sparse_zero(model->K);
    memset(R0, 0, ne * sizeof *R0);
    TEST_OK(end_moment_assemble(&em, model, state, lambda, R0, 1));
    double worst = 0.0, scale = 0.0;
    for (int k = 0; k < em.n; k++)
        for (int c = 3; c < 6; c++) {
            size_t i = 6 * em.nodes[k] + (size_t)c;
            int64_t j = model->eq[i];
            TEST_CHECK(j >= 0, "end node dof %zu is free", i);
            double keep = state[i];
            memset(Rp, 0, ne * sizeof *Rp);
            memset(Rm, 0, ne * sizeof *Rm);
            state[i] = keep + hstep;
            TEST_OK(end_moment_assemble(&em, model, state, lambda, Rp, 0));
            state[i] = keep - hstep;
            TEST_OK(end_moment_assemble(&em, model, state, lambda, Rm, 0));
            state[i] = keep;
            memset(e, 0, ne * sizeof *e);
            e[j] = 1.0;
            fin_sparse_multiply(model->K, e, col);
            for (size_t r = 0; r < ne; r++) {
                double fd = (Rp[r] - Rm[r]) / (2.0 * hstep);
                worst = fmax(worst, fabs(fd - col[r]));
                scale = fmax(scale, fabs(col[r]));
            }
        }
    /* The hook must also produce a non-trivial residual and tangent. */
    if (verbose())
        printf("end moment tangent: max |K - FD| / max |K| = %.3g (max |K| %.3g)\n", worst / scale, scale);
    TEST_CHECK(scale > 1.0, "end moment tangent is %g: not assembled", scale);
    /* Central differences, step 1e-6 on O(1) directors: truncation ~ 1e-12 x the
     * third derivative, round-off ~ 1e-16 |R| / 1e-6; issue 5 asks 1e-6 relative. */
    TEST_CLOSE(worst / scale, 0.0, 1e-6, 0.0, "end moment tangent vs central differences of its residual");
    free(state);
    free(R0);
    free(Rp);
    free(Rm);
    free(e);
    free(col);
    fin_model_destroy(&model);
    fin_mesh_destroy(&mesh);
}

typedef struct tip_record {
    const fin_mesh *mesh;
    double L;
    const double *stops;
    int n_stops;
    int n;
    double times[32], minus_u[32], w[32];
} tip_record;

static int record_tip(void *context, const fin_model *model, double time)
{
    tip_record *r = context;
    if (r->n >= r->n_stops || r->n >= 32 || fabs(time - r->stops[r->n]) > 1e-9)
        return 0;
    double mu = 0.0, w = 0.0;
    for (size_t a = 0; a < r->mesh->n_points; a++)
        if (r->mesh->points[3 * a] > r->L - 1e-12) {
            mu -= 0.5 * model->state[6 * a];
            w += 0.5 * model->state[6 * a + 2];
        }
    r->times[r->n] = time;
    r->minus_u[r->n] = mu;
    r->w[r->n++] = w;
    return 0;
}

static void test_sze_cantilever_end_moment(void)
{
    quiet();
    const double L = 12.0, EI = 1.2e6 * 1.0 * 0.001 / 12.0, Mmax = 50.0 * M_PI / 3.0;
    /* Sze 3.2 table (MBDyn sze32_ref.dat): M/Mmax, -u and w (16 x 1 S4R, exact). */
    static const double ref[20][5] = {
        {0.05, 0.196, 0.196, 1.870, 1.870},     {0.10, 0.773, 0.774, 3.648, 3.648},
        {0.15, 1.698, 1.699, 5.249, 5.248},     {0.20, 2.916, 2.918, 6.600, 6.598},
        {0.25, 4.357, 4.361, 7.643, 7.639},     {0.30, 5.942, 5.945, 8.338, 8.333},
        {0.35, 7.582, 7.585, 8.671, 8.664},     {0.40, 9.191, 9.194, 8.646, 8.637},
        {0.45, 10.687, 10.688, 8.291, 8.281},   {0.50, 12.000, 12.000, 7.652, 7.639},
        {0.55, 13.075, 13.073, 6.788, 6.775},   {0.60, 13.875, 13.871, 5.772, 5.758},
        {0.65, 14.384, 14.377, 4.678, 4.665},   {0.70, 14.603, 14.595, 3.583, 3.571},
        {0.75, 14.556, 14.546, 2.556, 2.546},   {0.80, 14.280, 14.270, 1.656, 1.650},
        {0.85, 13.826, 13.818, 0.931, 0.926},   {0.90, 13.254, 13.247, 0.407, 0.405},
        {0.95, 12.625, 12.621, 0.099, 0.098},   {1.00, 12.000, 12.000, 0.000, 0.000}};
    /* make test: Sze's 16 x 1 mesh to a half circle (M/Mmax 0.25, 0.5); make
     * verify: the full circle, all 20 levels, on 64 x 1.  The element's
     * linearly interpolated directors give an element bending energy
     * EI/(2 l) |d_2 - d_1|^2 = 2 EI/l sin^2(dtheta/2) instead of EI/(2 l) dtheta^2,
     * so an element in equilibrium under M turns by asin(M l / EI) instead of
     * M l / EI: 16 x 1 is +0.69 % in -u at the half circle, -2.0 % in w at
     * 0.6 and -2.8 % in -u at the full circle (that model alone predicts
     * +0.65, -1.9, -2.7 %); 32 x 1: -0.79 %, 64 x 1: -0.30 %, 128 x 1: -0.18 %
     * at the full circle. */
    int full = verify_mode(), nx = full ? 64 : 16;
    double top = full ? 1.0 : 0.5, stops[20];
    int n_stops = 0;
    for (int i = 0; i < 20; i++)
        if (full || i == 4 || i == 9)
            stops[n_stops++] = ref[i][0] / top;
    fin_mesh *mesh = NULL;
    fin_model *model = NULL;
    end_moment em;
    fin_newton_settings s;
    fin_newton_result r;
    TEST_OK(cantilever_moment_model(nx, top * Mmax, &mesh, &model, &em));
    tip_record rec;
    memset(&rec, 0, sizeof rec);
    rec.mesh = mesh, rec.L = L, rec.stops = stops, rec.n_stops = n_stops;
    fin_newton_settings_default(&s);
    s.line_search_tolerance = 0.0; /* bending-dominated: plain Newton (test_benchmarks.c, 3.1) */
    s.stops = stops;
    s.n_stops = n_stops;
    s.on_step = record_tip;
    s.context = &rec;
    s.initial_step = s.max_step = full ? 0.025 : 0.05;
    TEST_OK(fin_newton_solve(model, &s, &r));
    if (verbose())
        printf("sze 3.2: %zu steps, %ld iterations, %ld failed attempts\n", r.n_steps,
               r.total_iterations, r.failed_attempts);
    fin_newton_result_free(&r);
    TEST_CHECK(rec.n == n_stops, "recorded %d of %d load levels", rec.n, n_stops);
    for (int i = 0, k = 0; i < 20; i++) {
        if (!(full || i == 4 || i == 9))
            continue;
        double M = ref[i][0] * Mmax, kappa = M / EI;
        double mu_exact = L - sin(kappa * L) / kappa, w_exact = (1.0 - cos(kappa * L)) / kappa;
        /* the transcribed exact columns agree with the closed form (3 decimals) */
        TEST_CLOSE(ref[i][2], mu_exact, 6e-4, 0.0, "table -u (exact) vs closed form");
        TEST_CLOSE(ref[i][4], w_exact, 6e-4, 0.0, "table w (exact) vs closed form");
        double mu = rec.minus_u[k], w = rec.w[k++];
        if (verbose())
            printf("sze 3.2 M/Mmax %.2f: -u %.4f (exact %.4f, %+.2f %%)  w %.4f (exact %.4f, %+.2f %%)\n",
                   ref[i][0], mu, mu_exact, 100 * (mu - mu_exact) / mu_exact, w, w_exact,
                   w_exact != 0.0 ? 100 * (w - w_exact) / w_exact : 0.0);
        /* Issue 5: within 2 % (the mesh's discretization error is part of the
         * comparison, see above).  w passes through zero at the full circle
         * (and is 0.8 % of the tip displacement at 0.95), where a relative
         * error means nothing: where |w| < 10 % of the tip displacement's
         * magnitude |(u, w)| (M/Mmax >= 0.85), 2 % of that magnitude is the
         * tolerance instead. */
        double scale = hypot(mu_exact, w_exact);
        TEST_CLOSE(mu, mu_exact, 0.0, 0.02, "Sze 3.2 tip -u within 2 % of the exact value");
        if (fabs(w_exact) >= 0.1 * scale)
            TEST_CLOSE(w, w_exact, 0.0, 0.02, "Sze 3.2 tip w within 2 % of the exact value");
        else
            TEST_CLOSE(w, w_exact, 0.02 * scale, 0.0, "Sze 3.2 tip w within 2 % of |tip displacement|");
    }
    fin_model_destroy(&model);
    fin_mesh_destroy(&mesh);
}

/* --- 3.5: pull-out of an open-ended cylinder --------------------------------- */

typedef struct pullout_record {
    size_t a, b, c;
    const double *stops;
    int n_stops;
    int n;
    double times[32], wa[32], ub[32], uc[32];
} pullout_record;

static int record_pullout(void *context, const fin_model *model, double time)
{
    pullout_record *r = context;
    if (r->n >= r->n_stops || r->n >= 32 || fabs(time - r->stops[r->n]) > 1e-9)
        return 0;
    r->times[r->n] = time;
    r->wa[r->n] = model->state[6 * r->a + 2];
    r->ub[r->n] = -model->state[6 * r->b];
    r->uc[r->n++] = -model->state[6 * r->c];
    return 0;
}

static void test_sze_cylinder_pullout(void)
{
    if (!verify_mode()) {
        test_skip("Sze 3.5 cylinder pull-out: make verify (FINESSE_VERIFY=1)");
        return;
    }
    quiet();
    /* Sze 3.5 table (MBDyn sze35_ref.dat; 24 x 36 octant): P/Pmax, w_A, -u_B, -u_C. */
    static const double ref[23][4] = {
        {0.025, 0.819, 0.864, 0.872}, {0.05, 1.260, 1.471, 1.493},  {0.075, 1.527, 1.901, 1.946},
        {0.10, 1.707, 2.217, 2.293},  {0.15, 1.936, 2.641, 2.792},  {0.20, 2.079, 2.904, 3.106},
        {0.25, 2.180, 3.087, 3.310},  {0.30, 2.257, 3.227, 3.452},  {0.35, 2.321, 3.342, 3.556},
        {0.40, 2.376, 3.443, 3.632},  {0.45, 2.425, 3.539, 3.688},  {0.50, 2.473, 3.653, 3.718},
        {0.525, 2.543, 4.061, 3.580}, {0.55, 2.577, 4.171, 3.518},  {0.60, 2.618, 4.274, 3.452},
        {0.65, 2.648, 4.338, 3.410},  {0.70, 2.672, 4.385, 3.378},  {0.75, 2.692, 4.423, 3.353},
        {0.80, 2.710, 4.455, 3.332},  {0.85, 2.726, 4.483, 3.313},  {0.90, 2.741, 4.508, 3.297},
        {0.95, 2.755, 4.530, 3.283},  {1.00, 2.768, 4.551, 3.269}};
    const double R = 4.953, L = 10.35, h = 0.094, E = 10.5e6, nu = 0.3125, Pmax = 40000.0;
    const int na = 24, nc = 36; /* axial (mid plane to free end) x circumferential */
    double stops[23];
    for (int i = 0; i < 23; i++)
        stops[i] = ref[i][0];
    fin_mesh *mesh = NULL;
    fin_model *model = NULL;
    fin_newton_settings s;
    fin_newton_result r;
    TEST_OK(test_mesh_strip(1.0, 1.0, na, nc, &mesh));
    /* (x, y) of the strip -> axial s = y_cyl in [0, L/2] and theta in [0, pi/2]:
     * (R cos theta, s, R sin theta), outward normal; s = 0 is the mid plane. */
    for (size_t p = 0; p < mesh->n_points; p++) {
        double sa = 0.5 * L * mesh->points[3 * p], th = 0.5 * M_PI * mesh->points[3 * p + 1];
        mesh->points[3 * p] = R * cos(th);
        mesh->points[3 * p + 1] = sa;
        mesh->points[3 * p + 2] = R * sin(th);
    }
    TEST_OK(fin_model_create(mesh, &model));
    fin_material mat;
    memset(&mat, 0, sizeof mat);
    mat.model = FIN_MATERIAL_SVK;
    mat.mu = E / (2.0 * (1.0 + nu));
    mat.lambda = E * nu / ((1.0 + nu) * (1.0 - 2.0 * nu));
    TEST_OK(fin_model_set_section(model, 0, h, 0.0, 2, &mat));
    model->force = fin_calloc(6 * model->n_nodes, sizeof *model->force);
    TEST_CHECK(model->force != NULL, "out of memory");
    pullout_record rec;
    memset(&rec, 0, sizeof rec);
    for (int i = 0; i <= na; i++)
        for (int j = 0; j <= nc; j++) {
            size_t a = (size_t)i * (size_t)(nc + 1) + (size_t)j;
            /* symmetry planes: the normal translation and the normal director
             * component vanish (the director stays in the plane) */
            if (i == 0) { /* mid plane y = 0 */
                fin_model_fix(model, a, 1, 0.0);
                fin_model_fix(model, a, 4, 0.0);
            }
            if (j == 0) { /* plane z = 0 */
                fin_model_fix(model, a, 2, 0.0);
                fin_model_fix(model, a, 5, 0.0);
            }
            if (j == nc) { /* plane x = 0 */
                fin_model_fix(model, a, 0, 0.0);
                fin_model_fix(model, a, 3, 0.0);
            }
        }
    rec.a = (size_t)nc;                            /* i = 0, theta = pi/2: load point */
    rec.b = 0;                                     /* i = 0, theta = 0 */
    rec.c = (size_t)na * (size_t)(nc + 1);         /* free end, theta = 0 */
    model->force[6 * rec.a + 2] = 0.25 * Pmax;      /* a quarter of P in the octant */
    TEST_OK(fin_model_finalize(model));
    fin_newton_settings_default(&s);
    /* Load control, plain Newton, steps of at most 0.025 landing on the table's
     * levels: the step from 0.5 to 0.525 jumps the snap-through to the far
     * branch (17 iterations).  With the energy line search (lstol 0.9) it
     * stalls at the limit point instead (t 0.5114, step cut below 1e-6). */
    s.line_search_tolerance = 0.0;
    s.stops = stops;
    s.n_stops = 23;
    s.on_step = record_pullout;
    s.context = &rec;
    s.initial_step = 0.005;
    s.max_step = 0.025;
    rec.stops = stops;
    rec.n_stops = 23;
    int status = fin_newton_solve(model, &s, &r);
    if (verbose())
        printf("sze 3.5: status %d, %zu steps, %ld iterations, %ld failed attempts%s%s\n", status,
               r.n_steps, r.total_iterations, r.failed_attempts, r.failure[0] ? ": " : "", r.failure);
    fin_newton_result_free(&r);
    for (int k = 0; k < rec.n; k++) {
        const double *f = ref[k];
        if (verbose())
            printf("sze 3.5 P/Pmax %.3f: w_A %.4f (ref %.3f, %+.2f %%)  -u_B %.4f (ref %.3f, %+.2f %%)  -u_C %.4f (ref %.3f, %+.2f %%)\n",
                   f[0], rec.wa[k], f[1], 100 * (rec.wa[k] - f[1]) / f[1], rec.ub[k], f[2],
                   100 * (rec.ub[k] - f[2]) / f[2], rec.uc[k], f[3], 100 * (rec.uc[k] - f[3]) / f[3]);
    }
    TEST_OK(status);
    TEST_CHECK(rec.n == 23, "recorded %d of 23 load levels", rec.n);
    for (int k = 0; k < rec.n; k++) {
        /* Issue 5: within 2 % of the reference at every load level. */
        TEST_CLOSE(rec.wa[k], ref[k][1], 0.0, 0.02, "Sze 3.5 w_A within 2 %");
        TEST_CLOSE(rec.ub[k], ref[k][2], 0.0, 0.02, "Sze 3.5 -u_B within 2 %");
        TEST_CLOSE(rec.uc[k], ref[k][3], 0.0, 0.02, "Sze 3.5 -u_C within 2 %");
    }
    fin_model_destroy(&model);
    fin_mesh_destroy(&mesh);
}

TEST_MAIN(TEST(test_end_moment_tangent), TEST(test_sze_cantilever_end_moment),
          TEST(test_sze_cylinder_pullout))
