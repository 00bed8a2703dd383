/* test_shell.c: the 4-node director shell element (solver/shell.c).
 *
 * Finite-difference checks of force against energy and tangent against force
 * on random deformed states, rigid-body invariance, the membrane and bending
 * patch tests on the MacNeal-Harder 5-element distorted patch, and a thin
 * cantilever (span/thickness 100 and 1000) against Euler-Bernoulli to show
 * that the element does not lock.  Materials are inline (shell_test_support.h).
 */
#include "log.h"
#include "shell.h"
#include "test.h"

#include "shell_test_support.h"

#include <stdlib.h>

static double frand(unsigned *seed)
{
    *seed = *seed * 1103515245u + 12345u;
    return ((*seed >> 8) & 0xffffff) / (double)0xffffff * 2.0 - 1.0;
}

static void random_element(unsigned *seed, double X[12], double D[12], double q[24], double size,
                           double amplitude)
{
    const double base[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
    for (int a = 0; a < 4; a++) {
        X[3 * a] = size * (base[a][0] + 0.2 * frand(seed));
        X[3 * a + 1] = size * (base[a][1] + 0.2 * frand(seed));
        X[3 * a + 2] = size * 0.15 * frand(seed);
        double d[3] = {0.2 * frand(seed), 0.2 * frand(seed), 1.0};
        double n = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        for (int m = 0; m < 3; m++)
            D[3 * a + m] = d[m] / n;
    }
    for (int i = 0; i < 12; i++)
        q[i] = amplitude * size * frand(seed);
    for (int i = 12; i < 24; i++)
        q[i] = amplitude * frand(seed);
}

static double norm(int n, const double *v)
{
    double s = 0.0;
    for (int i = 0; i < n; i++)
        s += v[i] * v[i];
    return sqrt(s);
}

/* Relative FD errors of f vs energy and K vs f at one state. */
static int fd_errors(const fin_shell_section *section, const double X[12], const double D[12],
                     const double q0[24], double *err_f, double *err_K, double *asym)
{
    double alpha = 0.0, Pi, f[24], K[576], q[24], fd[24], Kfd[576];
    int status = fin_shell_quad_evaluate(section, X, D, q0, &alpha, &Pi, f, K, NULL);
    if (status)
        return status;
    double alpha0 = alpha;
    for (int i = 0; i < 24; i++) {
        double h = 1e-6 * (i < 12 ? 1.0 : 0.1);
        double Pp, Pm, fp[24], fm[24];
        memcpy(q, q0, sizeof q);
        q[i] += h;
        alpha = alpha0;
        if ((status = fin_shell_quad_evaluate(section, X, D, q, &alpha, &Pp, fp, NULL, NULL)))
            return status;
        q[i] -= 2 * h;
        alpha = alpha0;
        if ((status = fin_shell_quad_evaluate(section, X, D, q, &alpha, &Pm, fm, NULL, NULL)))
            return status;
        fd[i] = (Pp - Pm) / (2 * h);
        for (int j = 0; j < 24; j++)
            Kfd[24 * j + i] = (fp[j] - fm[j]) / (2 * h);
    }
    double df[24], dK[576];
    for (int i = 0; i < 24; i++)
        df[i] = fd[i] - f[i];
    for (int i = 0; i < 576; i++)
        dK[i] = Kfd[i] - K[i];
    *err_f = norm(24, df) / norm(24, f);
    *err_K = norm(576, dK) / norm(576, K);
    double as = 0.0;
    for (int i = 0; i < 24; i++)
        for (int j = 0; j < 24; j++)
            as = fmax(as, fabs(K[24 * i + j] - K[24 * j + i]));
    *asym = as / norm(576, K);
    return 0;
}

static void test_shell_finite_differences(void)
{
    unsigned seed = 12345u;
    test_lame nh = test_lame_from(1.0, 0.45), svk = test_lame_from(1.2e6, 0.3);
    for (int trial = 0; trial < 8; trial++) {
        fin_shell_section section = {0.0, 0.0, 2, test_neo_hookean, &nh};
        section.thickness = (trial % 2) ? 0.39 : 0.05;
        section.node_offset = (trial % 4) >= 2 ? 1.0 : 0.0;
        section.thickness_points = trial >= 4 ? 3 : 2;
        if (trial == 5 || trial == 6) {
            section.material = test_svk;
            section.material_context = &svk;
        }
        double X[12], D[12], q[24], ef, eK, as;
        random_element(&seed, X, D, q, 2.0, 0.1);
        int status = fd_errors(&section, X, D, q, &ef, &eK, &as);
        TEST_CHECK(status == 0, "trial %d: element evaluation failed", trial);
        if (getenv("FINESSE_TEST_VERBOSE"))
            printf("FD trial %d: force %.2e tangent %.2e asymmetry %.2e\n", trial, ef, eK, as);
        /* Central differences, step 1e-6: truncation ~1e-12, round-off ~1e-9. */
        TEST_CHECK(ef <= 1e-6, "trial %d: force vs FD of energy: relative error %.3g", trial, ef);
        TEST_CHECK(eK <= 1e-6, "trial %d: tangent vs FD of force: relative error %.3g", trial, eK);
        /* A hyperelastic element's Hessian is symmetric up to round-off. */
        TEST_CHECK(as <= 1e-12, "trial %d: tangent asymmetry %.3g", trial, as);
    }
}

static void rotation(const double axis[3], double angle, double R[9])
{
    double n = norm(3, axis), k[3] = {axis[0] / n, axis[1] / n, axis[2] / n};
    double c = cos(angle), s = sin(angle);
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            R[3 * i + j] = (i == j ? c : 0.0) + (1 - c) * k[i] * k[j];
    R[1] -= s * k[2];
    R[2] += s * k[1];
    R[3] += s * k[2];
    R[5] -= s * k[0];
    R[6] -= s * k[1];
    R[7] += s * k[0];
}

static void test_shell_rigid_body(void)
{
    unsigned seed = 99u;
    test_lame nh = test_lame_from(1.0, 0.45);
    fin_shell_section section = {0.39, 0.0, 2, test_neo_hookean, &nh};
    double X[12], D[12], q[24], R[9], axis[3] = {0.3, -1.0, 0.5};
    random_element(&seed, X, D, q, 2.0, 0.0);
    rotation(axis, 2.0, R);
    for (int a = 0; a < 4; a++)
        for (int i = 0; i < 3; i++) {
            double x = 1.5 * (i + 1), d = 0.0;
            for (int j = 0; j < 3; j++) {
                x += R[3 * i + j] * X[3 * a + j];
                d += R[3 * i + j] * D[3 * a + j];
            }
            q[3 * a + i] = x - X[3 * a + i];
            q[12 + 3 * a + i] = d - D[3 * a + i];
        }
    /* Compare with a stretched state's scale. */
    double alpha = 0.0, Pi, f[24], Pi_ref, f_ref[24], q_ref[24];
    TEST_OK(fin_shell_quad_evaluate(&section, X, D, q, &alpha, &Pi, f, NULL, NULL));
    for (int i = 0; i < 24; i++)
        q_ref[i] = i < 12 ? 0.01 * X[i] : 0.0;
    alpha = 0.0;
    TEST_OK(fin_shell_quad_evaluate(&section, X, D, q_ref, &alpha, &Pi_ref, f_ref, NULL, NULL));
    /* Rigid motion: zero strain; only round-off in g.g - G.G remains. */
    TEST_CHECK(fabs(Pi) <= 1e-12 * Pi_ref, "rigid-body energy %.3g (1%% stretch: %.3g)", Pi, Pi_ref);
    TEST_CHECK(norm(24, f) <= 1e-10 * norm(24, f_ref), "rigid-body force %.3g (1%% stretch: %.3g)",
               norm(24, f), norm(24, f_ref));
}

/* --- small dense assembly for patches --------------------------------------- */

typedef struct patch {
    int n_nodes, n_elements;
    const double *X; /* 3 n */
    double *D;       /* 3 n */
    const int *conn; /* 4 per element */
    double *alpha;
} patch;

static int patch_assemble(const fin_shell_section *section, const patch *p, const double *U,
                          double *F, double *K)
{
    int n = 6 * p->n_nodes;
    memset(F, 0, (size_t)n * sizeof *F);
    if (K)
        memset(K, 0, (size_t)n * (size_t)n * sizeof *K);
    for (int e = 0; e < p->n_elements; e++) {
        double Xe[12], De[12], qe[24], fe[24], Ke[576];
        int map[24];
        for (int s = 0; s < 8; s++)
            for (int m = 0; m < 3; m++) {
                int node = p->conn[4 * e + s % 4];
                map[3 * s + m] = 6 * node + (s < 4 ? m : 3 + m);
            }
        for (int a = 0; a < 4; a++)
            for (int m = 0; m < 3; m++) {
                Xe[3 * a + m] = p->X[3 * p->conn[4 * e + a] + m];
                De[3 * a + m] = p->D[3 * p->conn[4 * e + a] + m];
            }
        for (int i = 0; i < 24; i++)
            qe[i] = U[map[i]];
        int status = fin_shell_quad_evaluate(section, Xe, De, qe, &p->alpha[e], NULL, fe,
                                             K ? Ke : NULL, NULL);
        if (status)
            return status;
        for (int i = 0; i < 24; i++) {
            F[map[i]] += fe[i];
            if (K)
                for (int j = 0; j < 24; j++)
                    K[(size_t)n * (size_t)map[i] + (size_t)map[j]] += Ke[24 * i + j];
        }
    }
    return 0;
}

/* Newton on the free dofs (fixed[i] = 1: U[i] stays). Returns max |update| of the last iteration. */
static int patch_solve(const fin_shell_section *section, const patch *p, const int *fixed,
                       double *U, int linear, double *last_update)
{
    int n = 6 * p->n_nodes, nf = 0;
    int *free_index = calloc((size_t)n, sizeof *free_index);
    double *F = calloc((size_t)n, sizeof *F), *K = calloc((size_t)n * (size_t)n, sizeof *K);
    double *A = calloc((size_t)n * (size_t)n, sizeof *A), *b = calloc((size_t)n, sizeof *b);
    int status = 0;
    for (int i = 0; i < n; i++)
        free_index[i] = fixed[i] ? -1 : nf++;
    *last_update = INFINITY;
    for (int it = 0; it < (linear ? 1 : 30); it++) {
        if (linear) {
            /* K at the reference; right-hand side from the prescribed values. */
            double *Z = calloc((size_t)n, sizeof *Z);
            status = patch_assemble(section, p, Z, F, K);
            free(Z);
            if (status)
                break;
            for (int i = 0; i < n; i++) {
                F[i] = 0.0;
                for (int j = 0; j < n; j++)
                    if (fixed[j])
                        F[i] += K[(size_t)n * i + j] * U[j];
            }
        } else if ((status = patch_assemble(section, p, U, F, K)))
            break;
        for (int i = 0; i < n; i++) {
            if (free_index[i] < 0)
                continue;
            b[free_index[i]] = -F[i];
            for (int j = 0; j < n; j++)
                if (free_index[j] >= 0)
                    A[(size_t)nf * free_index[i] + free_index[j]] = K[(size_t)n * i + j];
        }
        if ((status = test_dense_solve(nf, A, b)))
            break;
        double mx = 0.0;
        for (int i = 0; i < n; i++)
            if (free_index[i] >= 0) {
                U[i] += b[free_index[i]];
                mx = fmax(mx, fabs(b[free_index[i]]));
            }
        *last_update = mx;
        if (mx < 1e-15)
            break;
    }
    free(free_index);
    free(F);
    free(K);
    free(A);
    free(b);
    return status;
}

/* MacNeal & Harder (1985) patch: 0.24 x 0.12 with 4 interior nodes. */
static const double mh_X[8 * 3] = {0, 0, 0, 0.24, 0, 0, 0.24, 0.12, 0, 0, 0.12, 0,
                                   0.04, 0.02, 0, 0.18, 0.03, 0, 0.16, 0.08, 0, 0.08, 0.08, 0};
static const int mh_conn[5 * 4] = {0, 1, 5, 4, 1, 2, 6, 5, 2, 3, 7, 6, 3, 0, 4, 7, 4, 5, 6, 7};

static void test_shell_membrane_patch(void)
{
    test_lame svk = test_lame_from(1.0e6, 0.25);
    fin_shell_section section = {0.001, 0.0, 2, test_svk, &svk};
    double D[24], alpha[5] = {0}, U[48] = {0};
    int fixed[48] = {0};
    for (int a = 0; a < 8; a++) {
        D[3 * a] = D[3 * a + 1] = 0.0;
        D[3 * a + 2] = 1.0;
    }
    patch p = {8, 5, mh_X, D, mh_conn, alpha};
    /* Homogeneous finite deformation with S33 = 0 (SVK): E33 = -lambda (E11+E22)/(lambda+2mu). */
    double F[2][2] = {{1.05, 0.02}, {-0.03, 0.97}};
    double E11 = 0.5 * (F[0][0] * F[0][0] + F[1][0] * F[1][0] - 1.0);
    double E22 = 0.5 * (F[0][1] * F[0][1] + F[1][1] * F[1][1] - 1.0);
    double E33 = -svk.lambda * (E11 + E22) / (svk.lambda + 2.0 * svk.mu);
    double l3 = sqrt(1.0 + 2.0 * E33);
    double exact[48];
    for (int a = 0; a < 8; a++) {
        const double *Xa = mh_X + 3 * a;
        exact[6 * a] = F[0][0] * Xa[0] + F[0][1] * Xa[1] - Xa[0];
        exact[6 * a + 1] = F[1][0] * Xa[0] + F[1][1] * Xa[1] - Xa[1];
        exact[6 * a + 2] = 0.0;
        exact[6 * a + 3] = exact[6 * a + 4] = 0.0;
        exact[6 * a + 5] = l3 - 1.0;
        if (a < 4)
            for (int m = 0; m < 3; m++) {
                fixed[6 * a + m] = 1;
                U[6 * a + m] = exact[6 * a + m];
            }
    }
    double last;
    TEST_OK(patch_solve(&section, &p, fixed, U, 0, &last));
    double err = 0.0;
    for (int i = 0; i < 48; i++)
        err = fmax(err, fabs(U[i] - exact[i]));
    /* Exact homogeneous state is in the element space: round-off only. */
    if (getenv("FINESSE_TEST_VERBOSE"))
        printf("membrane patch: max dof error %.2e\n", err);
    TEST_CHECK(err <= 1e-12, "membrane patch: max dof error %.3g (last update %.3g)", err, last);
}

static void test_shell_bending_patch(void)
{
    test_lame svk = test_lame_from(1.0e6, 0.25);
    fin_shell_section section = {0.001, 0.0, 2, test_svk, &svk};
    double D[24], alpha[5] = {0}, U[48] = {0};
    int fixed[48] = {0};
    for (int a = 0; a < 8; a++) {
        D[3 * a] = D[3 * a + 1] = 0.0;
        D[3 * a + 2] = 1.0;
    }
    patch p = {8, 5, mh_X, D, mh_conn, alpha};
    /* Linear constant-curvature state w = k (x^2 + xy + y^2)/2, director tilt -grad w. */
    double k = 1e-3, exact[48];
    for (int a = 0; a < 8; a++) {
        double x = mh_X[3 * a], y = mh_X[3 * a + 1];
        exact[6 * a] = exact[6 * a + 1] = 0.0;
        exact[6 * a + 2] = 0.5 * k * (x * x + x * y + y * y);
        exact[6 * a + 3] = -k * (x + 0.5 * y);
        exact[6 * a + 4] = -k * (0.5 * x + y);
        exact[6 * a + 5] = 0.0;
        if (a < 4)
            for (int m = 0; m < 6; m++) {
                fixed[6 * a + m] = 1;
                U[6 * a + m] = exact[6 * a + m];
            }
    }
    double last;
    TEST_OK(patch_solve(&section, &p, fixed, U, 1, &last));
    double err = 0.0, scale = 0.0;
    for (int i = 0; i < 48; i++) {
        err = fmax(err, fabs(U[i] - exact[i]));
        scale = fmax(scale, fabs(exact[i]));
    }
    /* Linear patch test: exact to round-off (conditioning ~ (span/h)^2 = 1e4). */
    if (getenv("FINESSE_TEST_VERBOSE"))
        printf("bending patch: max dof error %.2e (scale %.2e)\n", err, scale);
    TEST_CHECK(err <= 1e-10 * scale, "bending patch: max dof error %.3g (scale %.3g)", err, scale);
}

/* Thin cantilever, linear: tip deflection vs Euler-Bernoulli P L^3 / (3 E I) (nu = 0). */
static double cantilever_tip(double thickness, int n_el)
{
    double L = 10.0, b = 1.0, E = 1.2e6, P = 1.0;
    int n_nodes = 2 * (n_el + 1);
    double *X = calloc((size_t)3 * n_nodes, sizeof *X), *D = calloc((size_t)3 * n_nodes, sizeof *D);
    int *conn = calloc((size_t)4 * n_el, sizeof *conn), *fixed = calloc((size_t)6 * n_nodes, sizeof *fixed);
    double *alpha = calloc((size_t)n_el, sizeof *alpha), *U = calloc((size_t)6 * n_nodes, sizeof *U);
    double *Fv = calloc((size_t)6 * n_nodes, sizeof *Fv);
    double *K = calloc((size_t)36 * n_nodes * n_nodes, sizeof *K);
    test_lame svk = test_lame_from(E, 0.0);
    fin_shell_section section = {thickness, 0.0, 2, test_svk, &svk};
    for (int i = 0; i <= n_el; i++)
        for (int j = 0; j < 2; j++) {
            int a = 2 * i + j;
            X[3 * a] = L * i / n_el;
            X[3 * a + 1] = b * j;
            D[3 * a + 2] = 1.0;
            if (i == 0)
                for (int m = 0; m < 6; m++)
                    fixed[6 * a + m] = 1;
        }
    for (int e = 0; e < n_el; e++) {
        conn[4 * e] = 2 * e;
        conn[4 * e + 1] = 2 * e + 2;
        conn[4 * e + 2] = 2 * e + 3;
        conn[4 * e + 3] = 2 * e + 1;
    }
    patch p = {n_nodes, n_el, X, D, conn, alpha};
    double tip = NAN;
    if (patch_assemble(&section, &p, U, Fv, K) == 0) {
        int n = 6 * n_nodes, nf = 0;
        int *idx = calloc((size_t)n, sizeof *idx);
        for (int i = 0; i < n; i++)
            idx[i] = fixed[i] ? -1 : nf++;
        double *A = calloc((size_t)nf * nf, sizeof *A), *rhs = calloc((size_t)nf, sizeof *rhs);
        for (int i = 0; i < n; i++)
            for (int j = 0; j < n; j++)
                if (idx[i] >= 0 && idx[j] >= 0)
                    A[(size_t)nf * idx[i] + idx[j]] = K[(size_t)n * i + j];
        rhs[idx[6 * (2 * n_el) + 2]] = 0.5 * P;
        rhs[idx[6 * (2 * n_el + 1) + 2]] = 0.5 * P;
        if (test_dense_solve(nf, A, rhs) == 0)
            tip = rhs[idx[6 * (2 * n_el) + 2]];
        free(A);
        free(rhs);
        free(idx);
    }
    double I = b * thickness * thickness * thickness / 12.0;
    double exact = P * L * L * L / (3.0 * E * I);
    free(X), free(D), free(conn), free(fixed), free(alpha), free(U), free(Fv), free(K);
    return tip / exact;
}

static void test_shell_thin_cantilever_no_locking(void)
{
    /* L/h = 100 and 1000 with 16 x 1 elements.  Timoshenko shear adds
     * (3 E I)/(k G A L^2) ~ 1e-4 at L/h = 100; discretization of MITC4 in pure
     * shear-free bending with linear moment: < 1 %.  A locking element would
     * give a ratio << 1 (ratio ~ (h/L)^2 for full integration). */
    double r100 = cantilever_tip(0.1, 16), r1000 = cantilever_tip(0.01, 16);
    if (getenv("FINESSE_TEST_VERBOSE"))
        printf("linear cantilever tip / Euler-Bernoulli: L/h 100: %.6f, L/h 1000: %.6f\n", r100, r1000);
    TEST_CLOSE(r100, 1.0, 0.0, 0.01, "MITC4 16x1 linear cantilever, L/h = 100: within 1 %");
    TEST_CLOSE(r1000, 1.0, 0.0, 0.01, "MITC4 16x1 linear cantilever, L/h = 1000: within 1 %");
}

TEST_MAIN(TEST(test_shell_finite_differences), TEST(test_shell_rigid_body),
          TEST(test_shell_membrane_patch), TEST(test_shell_bending_patch),
          TEST(test_shell_thin_cantilever_no_locking))
