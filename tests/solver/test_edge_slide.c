/* test_edge_slide.c: the pull that holds a released free-edge node on its
 * curve (solver/edge_slide.h): closed forms and a finite-difference check of
 * its tangent.
 *
 * f = k (P(x) - x) is affine in x while the foot P stays inside one segment
 * (P = a + t t^T (x - a)) and constant-foot (P = vertex) past a segment's end,
 * so central differences of f are exact there up to round-off: the tangent
 * must match them to 1e-7 relative (h = 1e-6 mm on coordinates of order 10 mm,
 * round-off ~ 1e-16 * 10 / 1e-6 = 1e-9).
 *
 * The curve mode (after a CEF run) on a plate: the pull on nodes off the curve
 * is ramp(t) k (P - x), k = scale eps A_node, with A_node a quarter of each
 * adjoining cell (closed form of the uniform plate); a free-edge node with a
 * fixed translation is refused.
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#include "config.h"
#include "edge_slide.h"
#include "log.h"
#include "mesh_gen.h"
#include "setup.h"
#include "test.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* A bent polyline in space: six vertices on a helix of radius 10 mm. */
static void helix(double *segments, size_t *n)
{
    double v[6][3];
    for (int i = 0; i < 6; i++) {
        double a = 0.35 * i;
        v[i][0] = 10.0 * cos(a);
        v[i][1] = 10.0 * sin(a);
        v[i][2] = 1.5 * i;
    }
    for (int i = 0; i < 5; i++)
        for (int k = 0; k < 3; k++) {
            segments[6 * i + k] = v[i][k];
            segments[6 * i + 3 + k] = v[i + 1][k];
        }
    *n = 5;
}

/* Straight segment, point off its middle: |f| = k r toward the foot, no
 * tangential component; past its end the foot is the end vertex. */
static void test_pull_closed_form(void)
{
    const double seg[6] = {0.0, 0.0, 0.0, 4.0, 0.0, 0.0};
    const double k = 2.5;
    double x[3] = {1.5, 0.3, -0.4}, f[3], K[9];
    double r = fin_edge_slide_pull(seg, 1, x, k, f, K);
    TEST_CLOSE(r, 0.5, 1e-15, 0.0, "distance to a straight segment (3-4-5 triangle), round-off");
    TEST_CLOSE(f[0], 0.0, 1e-15, 0.0, "no pull along the segment");
    TEST_CLOSE(f[1], -k * 0.3, 1e-15, 0.0, "pull toward the foot, y");
    TEST_CLOSE(f[2], k * 0.4, 1e-15, 0.0, "pull toward the foot, z");
    /* K = k (I - t t^T) with t = e_x: nothing along x */
    TEST_CLOSE(K[0], 0.0, 1e-15, 0.0, "K_xx = 0 inside the segment: the node slides freely");
    TEST_CLOSE(K[4], k, 1e-15, 0.0, "K_yy = k");
    TEST_CLOSE(K[8], k, 1e-15, 0.0, "K_zz = k");
    double past[3] = {5.0, 0.0, 0.0};
    r = fin_edge_slide_pull(seg, 1, past, k, f, K);
    TEST_CLOSE(r, 1.0, 1e-15, 0.0, "past the end: distance to the end vertex");
    TEST_CLOSE(f[0], -k, 1e-15, 0.0, "past the end: pulled back to the vertex");
    TEST_CLOSE(K[0], k, 1e-15, 0.0, "past the end: K = k I (the foot is fixed)");
    double on[3] = {2.0, 0.0, 0.0};
    r = fin_edge_slide_pull(seg, 1, on, k, f, NULL);
    TEST_CLOSE(r, 0.0, 1e-15, 0.0, "a point on the curve");
    TEST_CLOSE(fabs(f[0]) + fabs(f[1]) + fabs(f[2]), 0.0, 1e-15, 0.0, "no pull on the curve");
}

/* Tangent against central differences of f at random points near the helix:
 * inside segments and past its ends. */
static void test_pull_tangent_fd(void)
{
    double seg[30];
    size_t n = 0;
    helix(seg, &n);
    srand(7);
    const double k = 3.0, h = 1e-6;
    double worst = 0.0;
    for (int trial = 0; trial < 200; trial++) {
        int s = trial % 5;
        double u = trial < 180 ? 0.05 + 0.9 * rand() / (double)RAND_MAX : (trial % 2 ? -0.3 : 1.3);
        if (trial >= 180)
            s = trial % 2 ? 0 : 4; /* beyond the curve's two ends */
        double x[3];
        for (int i = 0; i < 3; i++)
            x[i] = seg[6 * s + i] + u * (seg[6 * s + 3 + i] - seg[6 * s + i]) +
                   0.4 * (rand() / (double)RAND_MAX - 0.5);
        double f[3], K[9], fp[3], fm[3];
        fin_edge_slide_pull(seg, n, x, k, f, K);
        double scale = 0.0;
        for (int i = 0; i < 9; i++)
            scale = fmax(scale, fabs(K[i]));
        for (int j = 0; j < 3; j++) {
            double xp[3] = {x[0], x[1], x[2]}, xm[3] = {x[0], x[1], x[2]};
            xp[j] += h;
            xm[j] -= h;
            fin_edge_slide_pull(seg, n, xp, k, fp, NULL);
            fin_edge_slide_pull(seg, n, xm, k, fm, NULL);
            for (int i = 0; i < 3; i++) {
                double fd = -(fp[i] - fm[i]) / (2.0 * h); /* K = -df/dx */
                worst = fmax(worst, fabs(fd - K[3 * i + j]) / fmax(scale, 1e-300));
            }
        }
    }
    TEST_CHECK(worst <= 1e-7, "tangent vs central differences: worst relative error %.3g (f is piecewise affine: "
                              "exact up to round-off)", worst);
}

/* 4 x 4 plate of side 8 mm, annulus the bottom row, free edge the top row; the
 * curve is the top row moved by (0, d, 0). */
static void test_curve_mode_plate(void)
{
    const double L = 8.0, d = 0.3, eps = 2.0, scale = 5.0, cell = (L / 4) * (L / 4);
    fin_mesh *mesh = NULL;
    fin_config *cfg = NULL;
    fin_model *model = NULL;
    fin_setup_info info;
    fin_edge_slide *slide = NULL;
    fin_array *an = NULL, *fe = NULL;
    TEST_OK(test_mesh_strip(L, L, 4, 4, &mesh));
    TEST_OK(fin_mesh_add_point_array(mesh, "annulus", FIN_ARRAY_INT, 1, &an));
    TEST_OK(fin_mesh_add_point_array(mesh, "free_edge", FIN_ARRAY_INT, 1, &fe));
    double *u = calloc(3 * mesh->n_points, sizeof *u);
    for (size_t a = 0; a < mesh->n_points; a++) {
        an->ints[a] = mesh->points[3 * a + 1] < 1e-9;
        fe->ints[a] = mesh->points[3 * a + 1] > L - 1e-9;
        u[3 * a + 1] = d;
    }
    TEST_OK(fin_config_create_default(&cfg));
    TEST_OK(fin_setup_model(cfg, mesh, "plate", NULL, NULL, &model, &info));
    TEST_OK(fin_edge_slide_create_curve(model, mesh, u, eps, scale, 1, &slide));
    TEST_CHECK(slide->n_nodes == 5 && slide->n_segments == 4, "curve mode: %zu nodes, %zu segments (5, 4 expected)",
               slide->n_nodes, slide->n_segments);
    TEST_OK(fin_model_finalize(model));
    double *R = calloc((size_t)model->n_eq + 1, sizeof *R);
    const double times[2] = {0.3, 1.7}, ramps[2] = {0.3, 1.0}; /* ramp(t) = t, clamped to [0, 1] */
    for (int k = 0; k < 2; k++) {
        memset(R, 0, (size_t)model->n_eq * sizeof *R);
        TEST_OK(fin_edge_slide_assemble(slide, model, model->state, times[k], R, 0));
        double worst = 0.0;
        for (size_t i = 0; i < slide->n_nodes; i++) {
            size_t a = (size_t)slide->node[i];
            double x = mesh->points[3 * a];
            /* corners touch one cell, the others two: A = cell / 4 or cell / 2 */
            double area = (x < 1e-9 || x > L - 1e-9) ? 0.25 * cell : 0.5 * cell;
            double expect = -ramps[k] * scale * eps * area * d; /* R = -f, f = k (P - x) = k (0, d, 0) */
            for (int c = 0; c < 3; c++) {
                int64_t eq = model->eq[6 * a + (size_t)c];
                TEST_CHECK(eq >= 0, "curve mode: node %zu dof %d is not free", a, c);
                if (eq >= 0)
                    worst = fmax(worst, fabs(R[eq] - (c == 1 ? expect : 0.0)));
            }
        }
        TEST_CHECK(worst < 1e-12, "curve mode at t = %g: largest departure from ramp k (P - x): %.3g N",
                   times[k], worst);
    }
    free(R);
    fin_edge_slide_destroy(&slide);
    fin_model_destroy(&model);
    /* a free-edge node on the annulus: not pulled, and the curve ends where the annulus
     * motion puts it (here 0.7 mm along z), not at the file's place */
    size_t top_left = 0;
    for (size_t a = 0; a < mesh->n_points; a++)
        if (fe->ints[a] && mesh->points[3 * a] < 1e-9)
            top_left = a;
    an->ints[top_left] = 1;
    TEST_OK(fin_setup_model(cfg, mesh, "plate", NULL, NULL, &model, &info));
    for (int c = 0; c < 3; c++)
        fin_model_fix(model, top_left, c, c == 2 ? 0.7 : 0.0);
    TEST_OK(fin_edge_slide_create_curve(model, mesh, u, eps, scale, 1, &slide));
    int found = 0;
    for (size_t i = 0; i < slide->n_segments; i++)
        for (int end = 0; end < 2; end++) {
            const double *p = slide->segments + 6 * i + 3 * end;
            if (fabs(p[0] - mesh->points[3 * top_left]) < 1e-12 && fabs(p[1] - L) < 1e-12) {
                found = 1;
                TEST_CHECK(fabs(p[2] - 0.7) < 1e-12, "curve mode: the annulus end of the curve at z = %g, 0.7 "
                           "(the annulus motion) expected", p[2]);
            }
        }
    TEST_CHECK(found && slide->n_nodes == 4, "curve mode with an annulus corner: end found %d, %zu nodes (4 "
               "expected)", found, slide->n_nodes);
    fin_edge_slide_destroy(&slide);
    fin_model_destroy(&model);
    an->ints[top_left] = 0;
    /* a free-edge node whose translation is fixed cannot be pulled */
    TEST_OK(fin_setup_model(cfg, mesh, "plate", NULL, NULL, &model, &info));
    size_t corner = 0;
    for (size_t a = 0; a < mesh->n_points; a++)
        if (fe->ints[a])
            corner = a;
    fin_model_fix(model, corner, 1, 0.0);
    int rc = fin_edge_slide_create_curve(model, mesh, u, eps, scale, 1, &slide); /* (prints its error) */
    TEST_CHECK(rc != FIN_OK && slide == NULL, "curve mode: a fixed free-edge node was accepted");
    fin_model_destroy(&model);
    fin_config_destroy(&cfg);
    fin_mesh_destroy(&mesh);
    free(u);
}

TEST_MAIN(TEST(test_pull_closed_form), TEST(test_pull_tangent_fd), TEST(test_curve_mode_plate))
