/* test_balloon.c: inflated spherical balloon against the closed form
 * (issue 5, verification 4), neo-Hookean and Lee-Sacks.  FINESSE_VERIFY=1
 * uses the finer mesh. */
#include "log.h"
#include "model.h"
#include "newton.h"
#include "test.h"

#include "mesh_gen.h"

#include <math.h>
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

/* --- inflated spherical balloon -------------------------------------------
 * Incompressible membrane sphere (radius R, thickness H) at stretch l:
 *     p = 4 (H/R) W1 (1/l - 1/l^7),  W1 = dW/dI1,  I1 = 2 l^2 + l^-4
 * (neo-Hookean W1 = mu/2; Lee-Sacks W1 = c0/2 + c1 c2 (I1-3) exp(c2 (I1-3)^2)).
 * FE: octant with symmetry (u_i = 0 and director w_i = 0 on the plane x_i = 0),
 * pressure inside (outward normals), nearly incompressible 3D law; the mean
 * radius of the nodes gives l, compared with the closed-form p(l) at the
 * applied pressure. */
static double balloon_pressure(int lee_sacks, double l, double H_over_R)
{
    double I1 = 2 * l * l + pow(l, -4), W1;
    if (lee_sacks)
        W1 = 0.1 / 2 + 2.0 * 0.3 * (I1 - 3) * exp(0.3 * (I1 - 3) * (I1 - 3));
    else
        W1 = 0.5; /* mu = 1 */
    return 4 * H_over_R * W1 * (1 / l - pow(l, -7));
}

typedef struct balloon_record {
    const fin_mesh *mesh;
    int n;
    double times[8], stretch[8];
    const double *stops;
    int n_stops;
} balloon_record;

static int record_balloon(void *context, const fin_model *model, double time)
{
    balloon_record *r = context;
    if (r->n < r->n_stops && fabs(time - r->stops[r->n]) < 1e-9) {
        double sum = 0.0, R0 = 0.0;
        for (size_t a = 0; a < model->n_nodes; a++) {
            double x[3], l0 = 0.0, l = 0.0;
            for (int k = 0; k < 3; k++) {
                x[k] = model->X[3 * a + k] + model->state[6 * a + k];
                l += x[k] * x[k];
                l0 += model->X[3 * a + k] * model->X[3 * a + k];
            }
            sum += sqrt(l);
            R0 += sqrt(l0);
        }
        r->times[r->n] = time;
        r->stretch[r->n++] = sum / R0;
    }
    return 0;
}

static void balloon_case(int lee_sacks)
{
    fin_mesh *mesh = NULL;
    fin_model *model = NULL;
    fin_newton_settings s;
    fin_newton_result r;
    double R = 10.0, H = 0.1;
    int n = verify_mode() ? 8 : 6;
    TEST_OK(test_mesh_sphere_octant(R, n, &mesh));
    TEST_OK(fin_model_create(mesh, &model));
    fin_material mat;
    memset(&mat, 0, sizeof mat);
    /* target stretches and their closed-form pressures */
    double l_target[3], p_target[3];
    if (lee_sacks) {
        mat.model = FIN_MATERIAL_LEE_SACKS;
        mat.c0 = 0.1, mat.c1 = 2.0, mat.c2 = 0.3;
        mat.k = 1e4 * mat.c0; /* small-strain nu 0.49999 */
        l_target[0] = 1.2, l_target[1] = 1.5, l_target[2] = 1.0;
        /* the stretch where p reaches 1 MPa: bisection on the closed form */
        double lo = 1.0, hi = 3.0;
        for (int it = 0; it < 60; it++) {
            double mid = 0.5 * (lo + hi);
            if (balloon_pressure(1, mid, H / R) < 1.0)
                lo = mid;
            else
                hi = mid;
        }
        l_target[2] = 0.98 * lo;
    } else {
        mat.model = FIN_MATERIAL_NEO_HOOKEAN;
        mat.mu = 1.0;
        mat.lambda = 1e4; /* nu 0.49995 */
        /* up to just before the limit point l = 7^(1/6) = 1.38309 */
        l_target[0] = 1.1, l_target[1] = 1.2, l_target[2] = 1.28;
    }
    for (int i = 0; i < 3; i++)
        p_target[i] = balloon_pressure(lee_sacks, l_target[i], H / R);
    TEST_OK(fin_model_set_section(model, 0, H, 0.0, 2, &mat));
    for (size_t a = 0; a < mesh->n_points; a++)
        for (int k = 0; k < 3; k++)
            if (fabs(mesh->points[3 * a + k]) < 1e-9) {
                fin_model_fix(model, a, k, 0.0);
                fin_model_fix(model, a, 3 + k, 0.0);
            }
    model->pressure = p_target[2];
    TEST_OK(fin_model_finalize(model));
    fin_newton_settings_default(&s);
    double stops[3] = {p_target[0] / p_target[2], p_target[1] / p_target[2], 1.0};
    balloon_record rec;
    memset(&rec, 0, sizeof rec);
    rec.mesh = mesh;
    rec.stops = stops;
    rec.n_stops = 3;
    s.stops = stops;
    s.n_stops = 3;
    s.on_step = record_balloon;
    s.context = &rec;
    TEST_OK(fin_newton_solve(model, &s, &r));
    TEST_CHECK(rec.n == 3, "recorded %d of 3 load levels", rec.n);
    for (int i = 0; i < 3; i++) {
        double l = rec.stretch[i], p_closed = balloon_pressure(lee_sacks, l, H / R);
        double p_applied = stops[i] * p_target[2];
        if (getenv("FINESSE_TEST_VERBOSE"))
            printf("balloon %s: p %.6g  stretch FE %.5f (target %.5f)  closed-form p at FE stretch %.6g (%.3f %%)\n",
                   lee_sacks ? "Lee-Sacks" : "neo-Hookean", p_applied, l, l_target[i], p_closed,
                   100 * (p_closed - p_applied) / p_applied);
        /* Issue 5: pressure vs stretch within 1 % (thin shell H/R = 0.01: the
         * membrane theory's error is O(H/R); compressibility k/mu = 1e4). */
        TEST_CLOSE(p_closed, p_applied, 0.0, 0.01, "balloon pressure vs stretch within 1 %");
    }
    fin_newton_result_free(&r);
    fin_model_destroy(&model);
    fin_mesh_destroy(&mesh);
}

static void test_balloon_neo_hookean(void)
{
    quiet();
    balloon_case(0);
}

static void test_balloon_lee_sacks(void)
{
    quiet();
    balloon_case(1);
}


/* Mean stretch of the octant's nodes (radius / reference radius). */
static double mean_stretch(const fin_model *model)
{
    double sum = 0.0, R0 = 0.0;
    for (size_t a = 0; a < model->n_nodes; a++) {
        double l0 = 0.0, l = 0.0;
        for (int k = 0; k < 3; k++) {
            double x = model->X[3 * a + k] + model->state[6 * a + k];
            l += x * x;
            l0 += model->X[3 * a + k] * model->X[3 * a + k];
        }
        sum += sqrt(l);
        R0 += sqrt(l0);
    }
    return sum / R0;
}

typedef struct path_record {
    double p_ref;          /* MPa at load factor 1 */
    double H_over_R;
    int n;
    double stretch[512], pressure[512];
    double stop_stretch;   /* end the path here */
} path_record;

static int record_path(void *context, const fin_model *model, double load_factor)
{
    path_record *r = context;
    double l = mean_stretch(model);
    if (r->n < 512) {
        r->stretch[r->n] = l;
        r->pressure[r->n] = load_factor * r->p_ref;
        r->n++;
    }
    return l >= r->stop_stretch ? FIN_NEWTON_STOP : FIN_OK;
}

/* Neo-Hookean balloon through and beyond its limit point with arc-length path
 * following (issue 5, verification 4): the pressure peaks at l = 7^(1/6) =
 * 1.38309, pR/(mu H) = 1.239463, and falls after it.  Reference load 1.5x
 * the limit pressure (never reached: the path comes back down); the path is
 * followed to l = 3.  Every converged point on the path within 1 % of the
 * closed form (the same membrane-theory tolerance as above); the largest
 * pressure within 1 % of the limit value; the stretch at it near 1.383.
 * Nearly incompressible: lambda = 1000 mu (nu 0.4995, FEBio's usual bulk
 * modulus of 1000 mu); the compressibility's share of the error is O(mu/k).
 * At l ~ 2.5 the tangent has a soft mode (thickness h/l^2 = 0.016 mm at
 * R l = 25 mm): Newton alternates between a large step along it and its
 * correction.  With k/mu = 1000 (meshes 6 and 8) and 3000 (mesh 6) the path
 * passes it, 0 cuts, to l = 3; with 100, 500 and 10000 (mesh 6) the arc
 * length shrinks there until it stops at l ~ 2.5-2.6 (measured 12 Dec 2026,
 * build at 0215556; the issue note has the figures). */
static void test_balloon_path_following(void)
{
    quiet();
    fin_mesh *mesh = NULL;
    fin_model *model = NULL;
    fin_newton_settings s;
    fin_newton_result r;
    memset(&r, 0, sizeof r);
    const double R = 10.0, H = 0.1;
    TEST_OK(test_mesh_sphere_octant(R, verify_mode() ? 8 : 6, &mesh));
    TEST_OK(fin_model_create(mesh, &model));
    fin_material mat;
    memset(&mat, 0, sizeof mat);
    mat.model = FIN_MATERIAL_NEO_HOOKEAN;
    mat.mu = 1.0;
    mat.lambda = 1e3; /* nu 0.4995 (see above) */
    TEST_OK(fin_model_set_section(model, 0, H, 0.0, 2, &mat));
    for (size_t a = 0; a < mesh->n_points; a++)
        for (int k = 0; k < 3; k++)
            if (fabs(mesh->points[3 * a + k]) < 1e-9) {
                fin_model_fix(model, a, k, 0.0);
                fin_model_fix(model, a, 3 + k, 0.0);
            }
    const double p_limit = 1.239463 * mat.mu * H / R;
    path_record *rec = calloc(1, sizeof *rec);
    rec->p_ref = 1.5 * p_limit;
    rec->H_over_R = H / R;
    rec->stop_stretch = 3.0; /* the range l in [1, 3] */
    model->pressure = rec->p_ref;
    TEST_OK(fin_model_finalize(model));
    fin_newton_settings_default(&s);
    s.arc_length = 1;
    s.initial_step = 0.1;
    s.arc_max_steps = 400;
    s.target_iterations = 6;
    s.on_step = record_path;
    s.context = rec;
    TEST_OK(fin_newton_solve(model, &s, &r));
    TEST_CHECK(r.stopped, "the path reached its end stretch (last %.4f)", rec->n ? rec->stretch[rec->n - 1] : 0.0);
    double worst = 0.0, p_max = 0.0, l_at_max = 0.0;
    int after_limit = 0;
    for (int i = 0; i < rec->n; i++) {
        double l = rec->stretch[i], p = rec->pressure[i], pc = balloon_pressure(0, l, H / R);
        worst = fmax(worst, fabs(pc - p) / pc);
        if (p > p_max) {
            p_max = p;
            l_at_max = l;
        }
        after_limit += l > 1.6;
    }
    if (getenv("FINESSE_TEST_VERBOSE"))
        printf("balloon path: %d points to stretch %.3f, worst |p - p_closed|/p_closed %.3f %%, max p R/(mu H) "
               "%.5f at stretch %.4f, %ld iterations, %ld cuts\n",
               rec->n, rec->n ? rec->stretch[rec->n - 1] : 0.0, 100 * worst, p_max * R / (mat.mu * H), l_at_max,
               r.total_iterations, r.failed_attempts);
    TEST_CHECK(after_limit >= 3, "points beyond the limit point (%d with stretch > 1.6)", after_limit);
    TEST_CLOSE(worst, 0.0, 0.01, 0, "every point on the path within 1 % of the closed form");
    TEST_CLOSE(p_max, p_limit, 0, 0.01, "limit pressure within 1 % (1.239463 mu H / R)");
    TEST_CLOSE(l_at_max, 1.38309, 0.05, 0, "the peak near l = 7^(1/6) (path points are discrete)");
    free(rec);
    fin_newton_result_free(&r);
    fin_model_destroy(&model);
    fin_mesh_destroy(&mesh);
}

TEST_MAIN(TEST(test_balloon_neo_hookean), TEST(test_balloon_lee_sacks), TEST(test_balloon_path_following))
