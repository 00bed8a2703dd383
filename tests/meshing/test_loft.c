/* test_loft.c: curves, lofts, the O-grid disc, quality, tags and the annulus
 * mapping, all in memory (no files).
 */
#include "annulus_map.h"
#include "curve.h"
#include "lofting.h"
#include "log.h"
#include "mesh.h"
#include "quality.h"
#include "synthetic.h"
#include "test.h"

#include <math.h>
#include <string.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

static void circle_points(double r, double z, size_t n, double phase, double *xyz)
{
    for (size_t i = 0; i < n; i++) {
        double phi = phase + 2 * M_PI * (double)i / (double)n;
        xyz[3 * i] = r * cos(phi);
        xyz[3 * i + 1] = r * sin(phi);
        xyz[3 * i + 2] = z;
    }
}

/* Arc length, evaluation and projection of a spline circle. */
static void test_curve_circle(void)
{
    double xyz[3 * 128];
    fin_curve *c = NULL;
    circle_points(10, 0, 128, 0, xyz);
    TEST_OK(fin_curve_create(xyz, 128, 1, "circle", &c));
    /* Periodic cubic spline through 128 points: position error ~ r (h/r)^4 / 384 ~ 1e-9 mm,
     * the length error of the same order relative; quadrature adds < 1e-12. */
    TEST_CLOSE(fin_curve_length(c), 2 * M_PI * 10, 0, 1e-7, "spline interpolation error O(h^4)");
    double p[3], t[3], s = 0, d = 0;
    fin_curve_point_at(c, 0.3 * fin_curve_length(c), p, t);
    /* cubic interpolation bound 5/384 h^4 max|x(4)| = 5/384 h^4 / r^3 = 7.5e-7 mm (h = 0.49 mm) */
    TEST_CLOSE(sqrt(p[0] * p[0] + p[1] * p[1]), 10, 7.5e-7, 0, "point on the circle (spline error bound)");
    /* derivative bound h^3/24 max|x(4)| = 4.9e-6 per unit tangent, times r = 10 mm */
    TEST_CLOSE(t[0] * p[0] + t[1] * p[1], 0, 5e-5, 0, "tangent perpendicular to the radius");
    double q[3] = {p[0] * 1.2, p[1] * 1.2, 0.5};
    fin_curve_project(c, q, &s, &d, NULL);
    TEST_CLOSE(s, 0.3 * fin_curve_length(c), 1e-6, 0, "projection recovers the arc length");
    TEST_CLOSE(d, sqrt(4 + 0.25), 1e-6, 0, "projection distance");
    /* Round trip s -> point -> s at many places: Newton tolerances 1e-14 relative. */
    for (int i = 0; i < 50; i++) {
        double s0 = fin_curve_length(c) * i / 50.0, x[3];
        fin_curve_point_at(c, s0, x, NULL);
        fin_curve_project(c, x, &s, &d, NULL);
        double ds = fabs(s - s0);
        if (ds > 0.5 * fin_curve_length(c))
            ds = fin_curve_length(c) - ds;
        TEST_CHECK(ds < 1e-9 && d < 1e-9, "round trip at %d: ds %.3g d %.3g", i, ds, d);
    }
    TEST_OK(fin_curve_check_simple(c, "circle"));
    fin_curve_destroy(&c);
    /* Straight open curve: the natural spline through collinear, evenly spaced points is the line. */
    double line[] = {0, 0, 0, 1, 1, 0, 2, 2, 0, 3, 3, 0};
    TEST_OK(fin_curve_create(line, 4, 0, "line", &c));
    TEST_CLOSE(fin_curve_length(c), 3 * sqrt(2.0), 1e-12, 0, "straight line exact to round-off");
    fin_curve_destroy(&c);
}

static void test_curve_bad_inputs(void)
{
    fin_curve *c = NULL;
    double two[] = {0, 0, 0, 1, 0, 0};
    fin_log_capture(1);
    TEST_CHECK(fin_curve_create(two, 2, 1, "two.mrk.json", &c) == FIN_ERR_INPUT, "2 points refused");
    TEST_CHECK(strstr(fin_last_error(), "at least 3") != NULL, "message: %s", fin_last_error());
    double dup[] = {0, 0, 0, 1, 0, 0, 1, 0, 0, 0, 1, 0};
    TEST_CHECK(fin_curve_create(dup, 4, 1, "dup", &c) == FIN_ERR_INPUT, "coinciding points refused");
    /* A figure eight crosses itself. */
    double eight[3 * 40];
    for (int i = 0; i < 40; i++) {
        double t = 2 * M_PI * i / 40.0;
        eight[3 * i] = 10 * sin(t);
        eight[3 * i + 1] = 5 * sin(2 * t);
        eight[3 * i + 2] = 0;
    }
    TEST_OK(fin_curve_create(eight, 40, 1, "eight", &c));
    TEST_CHECK(fin_curve_check_simple(c, "eight.mrk.json") == FIN_ERR_INPUT, "figure eight refused");
    TEST_CHECK(strstr(fin_last_error(), "crosses itself") != NULL, "message: %s", fin_last_error());
    fin_curve_destroy(&c);
    fin_log_capture(0);
}

/* Loft between coaxial circles: planar trapezoids, area error of the inscribed
 * polygonal frustum ~ (pi/N)^2/6 relative: second order in the element size. */
static void test_loft_frustum_convergence(void)
{
    double r1 = 10, r2 = 6, hgt = 8, slant = sqrt((r1 - r2) * (r1 - r2) + hgt * hgt);
    double exact = M_PI * (r1 + r2) * slant, err[3];
    double a[3 * 256], f[3 * 256];
    circle_points(r1, 0, 256, 0, a);
    circle_points(r2, -hgt, 256, 0, f);
    fin_curve *ca = NULL, *cf = NULL;
    TEST_OK(fin_curve_create(a, 256, 1, "annulus", &ca));
    TEST_OK(fin_curve_create(f, 256, 1, "free edge", &cf));
    double sA = 0, sF = 0;
    for (int level = 0; level < 3; level++) {
        fin_loft_settings s;
        fin_loft_settings_default(&s);
        s.circumferential = 16 << level;
        s.radial = 4 << level;
        fin_mesh *mesh = NULL;
        TEST_OK(fin_loft_valve(ca, cf, &sA, &sF, 1, &s, &mesh));
        fin_mesh_quality q;
        TEST_OK(fin_mesh_quality_compute(mesh, &q));
        err[level] = fabs(q.area - exact) / exact;
        /* Every normal toward the atrium (+z: away from the free edge) and inward. */
        for (size_t c = 0; c < mesh->n_cells; c++) {
            double n[3], x[3];
            fin_cell_normal(mesh, c, n);
            fin_cell_centroid(mesh, c, x);
            TEST_CHECK(n[2] > 0 && n[0] * x[0] + n[1] * x[1] < 0, "cell %zu normal %g %g %g", c,
                       n[0], n[1], n[2]);
        }
        TEST_CHECK(q.n_inconsistent == 0, "consistent orientation");
        fin_mesh_destroy(&mesh);
    }
    /* Error ratio per halving: 4 for second order; the spline's own O(h^4) error
     * (1e-9) is far below. */
    TEST_CLOSE(err[0] / err[1], 4.0, 0.05, 0, "second-order convergence of the polygonal frustum");
    TEST_CLOSE(err[1] / err[2], 4.0, 0.05, 0, "second-order convergence of the polygonal frustum");
    double x16 = M_PI / 16, c16 = cos(x16);
    double area16 = 16 * (r1 + r2) * sin(x16) * sqrt((r1 - r2) * (r1 - r2) * c16 * c16 + hgt * hgt);
    TEST_CLOSE(err[0], 1 - area16 / exact, 1e-6, 0,
               "closed form of the inscribed 16-gon frustum's area deficit");
    fin_curve_destroy(&ca);
    fin_curve_destroy(&cf);
}

static void similarity(const double *x, double scale, double out[3])
{
    /* rotation about the axis (1, 2, 2)/3 by 0.4 rad, then scale, then translate */
    double ax[3] = {1.0 / 3, 2.0 / 3, 2.0 / 3}, th = 0.4, c = cos(th), s = sin(th);
    double d = ax[0] * x[0] + ax[1] * x[1] + ax[2] * x[2];
    double cr[3] = {ax[1] * x[2] - ax[2] * x[1], ax[2] * x[0] - ax[0] * x[2], ax[0] * x[1] - ax[1] * x[0]};
    double t[3] = {1.5, -2.0, 3.25};
    for (int k = 0; k < 3; k++)
        out[k] = scale * (x[k] * c + cr[k] * s + ax[k] * d * (1 - c)) + t[k];
}

/* The annulus map of a similarity-transformed curve is the transform itself at
 * every node on the curve: the spline, arc lengths and commissure positions are
 * all equivariant, so the only error is the Newton tolerances (1e-14 relative
 * on ~100 mm) and round-off: 1e-9 mm bounds it with margin. */
static void test_annulus_similarity(void)
{
    fin_synth_params p;
    fin_synth_case *sc = NULL;
    TEST_OK(fin_synth_params_default(3, &p));
    TEST_OK(fin_synth_build(&p, &sc));
    size_t n = sc->annulus[0].n;
    double *sys = fin_malloc(3 * n * sizeof *sys), csys[6];
    for (size_t i = 0; i < n; i++)
        similarity(sc->annulus[0].points + 3 * i, 1.07, sys + 3 * i);
    similarity(sc->commissures, 1.07, csys);
    similarity(sc->commissures + 3, 1.07, csys + 3);
    fin_curve *d = NULL, *s = NULL;
    TEST_OK(fin_curve_create(sc->annulus[0].points, n, 1, "dia", &d));
    TEST_OK(fin_curve_create(sys, n, 1, "sys", &s));
    double sd[2], ss[2];
    TEST_OK(fin_commissures_locate(d, sc->commissures, 2, NULL, 1e-6, "dia", sd));
    TEST_OK(fin_commissures_locate(s, csys, 2, NULL, 1e-6, "sys", ss));
    fin_annulus_pair pair = {d, s, sd, ss, 2};
    TEST_OK(fin_annulus_pair_check(&pair, "test"));
    double worst = 0;
    for (int i = 0; i < 500; i++) {
        double x[3], u[3], y[3], off = 0;
        fin_curve_point_at(d, fin_curve_length(d) * i / 500.0, x, NULL);
        fin_annulus_map_point(&pair, x, u, &off);
        similarity(x, 1.07, y);
        for (int k = 0; k < 3; k++) {
            double e = fabs(x[k] + u[k] - y[k]);
            if (e > worst)
                worst = e;
        }
    }
    TEST_CHECK(worst < 1e-9, "similarity reproduced to %.3g mm (bound 1e-9 mm)", worst);
    fin_free(sys);
    fin_curve_destroy(&d);
    fin_curve_destroy(&s);
    fin_synth_destroy(&sc);
}

/* Loft a synthetic case at element size h; returns the mesh. */
static int loft_case(int tc, double h, fin_mesh **out)
{
    fin_synth_params p;
    fin_synth_case *sc = NULL;
    fin_curve *a[2] = {NULL, NULL}, *f[2] = {NULL, NULL};
    int status = FIN_OK;
    FIN_TRY(fin_synth_params_default(tc, &p));
    FIN_TRY(fin_synth_build(&p, &sc));
    fin_loft_settings s;
    fin_loft_settings_default(&s);
    s.element_size = h;
    for (size_t l = 0; l < sc->n_pairs; l++) {
        FIN_TRY(fin_curve_create(sc->annulus[l].points, sc->annulus[l].n, sc->annulus[l].closed, "a", &a[l]));
        if (tc != 1)
            FIN_TRY(fin_curve_create(sc->free_edge[l].points, sc->free_edge[l].n, sc->free_edge[l].closed,
                                     "f", &f[l]));
    }
    if (tc == 1) {
        FIN_TRY(fin_loft_disc(a[0], &s, out));
    } else if (tc == 2) {
        FIN_TRY(fin_loft_leaflets((const fin_curve *const *)a, (const fin_curve *const *)f, 2, &s, out));
    } else {
        double sA[2], sF[2];
        FIN_TRY(fin_commissures_locate(a[0], sc->commissures, 2, NULL, 0.1, "a", sA));
        FIN_TRY(fin_commissures_locate(f[0], sc->commissures_free_edge, 2, NULL, 0.1, "f", sF));
        FIN_TRY(fin_commissures_order(a[0], sA, NULL, f[0], sF, NULL, 2, NULL));
        FIN_TRY(fin_loft_valve(a[0], f[0], sA, sF, 2, &s, out));
    }
cleanup:
    for (int l = 0; l < 2; l++) {
        fin_curve_destroy(&a[l]);
        fin_curve_destroy(&f[l]);
    }
    fin_synth_destroy(&sc);
    return status;
}

static size_t count_ints(const fin_array *a, int value)
{
    size_t n = 0;
    for (size_t i = 0; i < a->tuples; i++)
        n += a->ints[i] == value;
    return n;
}

/* Quality thresholds for all three cases at three sizes:
 *  - scaled Jacobian >= 0.5 (corner angles within 30..150 deg); measured >= 0.65;
 *  - skew <= 0.6 for TC1/TC2: the O-grid of TC1 has four nodes where three cells
 *    meet, where the best corner angle is 120 deg, skew cos 60 deg = 0.5
 *    (measured 0.42..0.53); skew <= 0.8 for TC3: the anterior free edge falls
 *    from 22 mm to 4 mm over ~19 mm of arc, at up to ~55 deg to the rulings, so
 *    the cells at the free edge there are parallelograms of ~40 deg (measured 0.74);
 *  - aspect ratio <= 3 (loft density keeps circumferential/radial ~ 2 where the
 *    leaflet is low; measured <= 2.5);
 *  - longest edge <= 1.6 h (the O-grid's ring and the rounding of counts).
 */
static void test_quality_three_cases(void)
{
    const double sizes[3] = {2.0, 1.0, 0.5};
    for (int tc = 1; tc <= 3; tc++)
        for (int k = 0; k < 3; k++) {
            fin_mesh *mesh = NULL;
            TEST_OK(loft_case(tc, sizes[k], &mesh));
            fin_mesh_quality q;
            TEST_OK(fin_mesh_quality_compute(mesh, &q));
            TEST_OK(fin_mesh_validate(mesh, "loft"));
            TEST_CHECK(q.min_scaled_jacobian >= 0.5, "TC%d h=%g: min scaled Jacobian %.3f", tc,
                       sizes[k], q.min_scaled_jacobian);
            TEST_CHECK(q.max_skew <= (tc == 3 ? 0.8 : 0.6), "TC%d h=%g: max skew %.3f", tc, sizes[k],
                       q.max_skew);
            TEST_CHECK(q.max_aspect <= 3.0, "TC%d h=%g: max aspect %.3f", tc, sizes[k], q.max_aspect);
            TEST_CHECK(q.max_edge <= 1.6 * sizes[k], "TC%d h=%g: max edge %.3f", tc, sizes[k], q.max_edge);
            TEST_CHECK(q.n_inconsistent == 0 && q.n_nonmanifold == 0, "TC%d orientation", tc);
            /* normals toward the atrium (+z) everywhere */
            for (size_t c = 0; c < mesh->n_cells; c++) {
                double n[3];
                fin_cell_normal(mesh, c, n);
                TEST_CHECK(n[2] > 0, "TC%d h=%g cell %zu: normal z %g", tc, sizes[k], c, n[2]);
            }
            fin_mesh_destroy(&mesh);
        }
}

static void test_tags(void)
{
    fin_mesh *mesh = NULL;
    /* TC1: boundary ring = annulus, no free edge, one leaflet, belly the central disc */
    TEST_OK(loft_case(1, 1.0, &mesh));
    fin_array *ann = fin_mesh_point_array(mesh, "annulus"), *fe = fin_mesh_point_array(mesh, "free_edge");
    fin_array *leaf = fin_mesh_cell_array(mesh, "leaflet"), *belly = fin_mesh_cell_array(mesh, "belly");
    TEST_CHECK(ann && fe && leaf && belly, "arrays present");
    size_t n_ann = count_ints(ann, 1);
    TEST_CHECK(n_ann == 64, "TC1 at 1 mm: 4 x 16 boundary nodes, got %zu", n_ann);
    TEST_CHECK(count_ints(fe, 1) == 0 && count_ints(leaf, 1) == mesh->n_cells, "TC1 tags");
    TEST_CHECK(count_ints(belly, 1) > 0 && count_ints(belly, 1) < mesh->n_cells / 2, "TC1 belly");
    for (size_t i = 0; i < mesh->n_points; i++) {
        double r = hypot(mesh->points[3 * i], mesh->points[3 * i + 1]);
        /* boundary nodes on the 32-point spline: bound 5/384 h^4 / r^3 = 1.9e-4 mm */
        TEST_CHECK((fabs(r - 10) < 2e-4) == (ann->ints[i] == 1), "annulus node %zu at r %g", i, r);
    }
    TEST_CHECK(fin_mesh_node_set(mesh, "annulus")->count == n_ann, "node set");
    fin_mesh_destroy(&mesh);

    /* TC3: two leaflets split at the commissures; every commissure cell touches... */
    TEST_OK(loft_case(3, 1.0, &mesh));
    leaf = fin_mesh_cell_array(mesh, "leaflet");
    fin_array *com = fin_mesh_cell_array(mesh, "commissure"), *coap = fin_mesh_cell_array(mesh, "coaptation");
    belly = fin_mesh_cell_array(mesh, "belly");
    ann = fin_mesh_point_array(mesh, "annulus");
    fe = fin_mesh_point_array(mesh, "free_edge");
    size_t n1 = count_ints(leaf, 1), n2 = count_ints(leaf, 2);
    TEST_CHECK(n1 > 0 && n2 > 0 && n1 + n2 == mesh->n_cells, "two leaflets %zu + %zu", n1, n2);
    /* posterior leaflet is the longer one: more cells around */
    TEST_CHECK(n2 > n1, "posterior (2) larger than anterior (1): %zu vs %zu", n2, n1);
    TEST_CHECK(count_ints(ann, 1) == count_ints(fe, 1), "same node count on both curves");
    /* adjacency: a belly cell never shares a node with the annulus, free edge, or a commissure cell */
    for (size_t c = 0; c < mesh->n_cells; c++) {
        const int64_t *ids = fin_mesh_cell_points(mesh, c);
        int touches_fe = 0;
        for (int k = 0; k < 4; k++)
            touches_fe |= fe->ints[ids[k]];
        if (touches_fe)
            TEST_CHECK(coap->ints[c] == 1, "cell %zu on the free edge is in the coaptation band", c);
        if (belly->ints[c])
            TEST_CHECK(!com->ints[c] && !coap->ints[c] && !touches_fe, "belly cell %zu", c);
    }
    /* the commissure band: each commissure gives cells on both leaflets */
    size_t com1 = 0, com2 = 0;
    for (size_t c = 0; c < mesh->n_cells; c++)
        if (com->ints[c])
            *(leaf->ints[c] == 1 ? &com1 : &com2) += 1;
    TEST_CHECK(com1 > 0 && com2 > 0, "commissure cells on both leaflets: %zu %zu", com1, com2);
    fin_mesh_destroy(&mesh);
}

/* TC3's closed annulus and free edge as curves @p a, @p f with the commissures
 * located on them (@p sA, @p sF: arc lengths, in matching order). */
static int tc3_curves(const fin_synth_case *sc, fin_curve **a, fin_curve **f, double sA[2], double sF[2])
{
    FIN_CALL(fin_curve_create(sc->annulus[0].points, sc->annulus[0].n, 1, "a", a));
    FIN_CALL(fin_curve_create(sc->free_edge[0].points, sc->free_edge[0].n, 1, "f", f));
    FIN_CALL(fin_commissures_locate(*a, sc->commissures, 2, NULL, 0.1, "a", sA));
    FIN_CALL(fin_commissures_locate(*f, sc->commissures_free_edge, 2, NULL, 0.1, "f", sF));
    return fin_commissures_order(*a, sA, NULL, *f, sF, NULL, 2, NULL);
}

/* Import of a lofted mesh tags the same annulus and free-edge nodes, and the
 * leaflets nearly the same (cells at the seams may go either way). */
static void test_import_matches_loft(void)
{
    fin_synth_params p;
    fin_synth_case *sc = NULL;
    TEST_OK(fin_synth_params_default(3, &p));
    TEST_OK(fin_synth_build(&p, &sc));
    fin_mesh *mesh = NULL, *copy = NULL;
    TEST_OK(loft_case(3, 1.0, &mesh));
    TEST_OK(fin_mesh_copy(mesh, &copy));
    fin_mesh_remove_point_array(copy, "annulus");
    fin_mesh_remove_point_array(copy, "free_edge");
    fin_mesh_remove_cell_array(copy, "leaflet");
    fin_curve *a = NULL, *f = NULL;
    double sA[2], sF[2];
    TEST_OK(tc3_curves(sc, &a, &f, sA, sF));
    fin_loft_settings s;
    fin_loft_settings_default(&s);
    TEST_OK(fin_tags_import(copy, a, f, sA, sF, 2, 0.01, &s));
    const char *names[2] = {"annulus", "free_edge"};
    for (int k = 0; k < 2; k++) {
        fin_array *x = fin_mesh_point_array(mesh, names[k]), *y = fin_mesh_point_array(copy, names[k]);
        for (size_t i = 0; i < mesh->n_points; i++)
            TEST_CHECK(x->ints[i] == y->ints[i], "%s node %zu: loft %d import %d", names[k], i,
                       x->ints[i], y->ints[i]);
    }
    fin_array *l1 = fin_mesh_cell_array(mesh, "leaflet"), *l2 = fin_mesh_cell_array(copy, "leaflet");
    size_t same = 0;
    for (size_t c = 0; c < mesh->n_cells; c++)
        same += l1->ints[c] == l2->ints[c];
    TEST_CHECK(same >= 0.98 * (double)mesh->n_cells, "leaflet agreement %zu of %zu", same, mesh->n_cells);
    fin_curve_destroy(&a);
    fin_curve_destroy(&f);
    fin_mesh_destroy(&mesh);
    fin_mesh_destroy(&copy);
    fin_synth_destroy(&sc);
}

/* Curves in opposite directions and commissures off their curve are refused. */
static void test_loft_bad_inputs(void)
{
    double a[3 * 64], f[3 * 64], r[3 * 64];
    circle_points(10, 0, 64, 0, a);
    circle_points(6, -8, 64, 0, f);
    for (int i = 0; i < 64; i++)
        memcpy(r + 3 * i, f + 3 * (63 - i), 3 * sizeof *r);
    fin_curve *ca = NULL, *cf = NULL, *cr = NULL;
    TEST_OK(fin_curve_create(a, 64, 1, "a", &ca));
    TEST_OK(fin_curve_create(f, 64, 1, "f", &cf));
    TEST_OK(fin_curve_create(r, 64, 1, "r", &cr));
    fin_log_capture(1);
    TEST_OK(fin_curves_check_direction(ca, cf, "test"));
    TEST_CHECK(fin_curves_check_direction(ca, cr, "test") == FIN_ERR_INPUT, "opposite refused");
    TEST_CHECK(strstr(fin_last_error(), "opposite directions") != NULL, "message %s", fin_last_error());
    double off[3] = {10, 0, 2}, s = 0;
    const char *label[1] = {"AS"};
    TEST_CHECK(fin_commissures_locate(ca, off, 1, label, 1.0, "commissures.mrk.json", &s) == FIN_ERR_INPUT,
               "commissure 2 mm off refused");
    TEST_CHECK(strstr(fin_last_error(), "(\"AS\") is 2.000 mm off") != NULL, "message %s", fin_last_error());
    /* three commissures in reverse order on the free edge */
    double pa[9], pf[9], sA[3], sF[3];
    for (int k = 0; k < 3; k++) {
        double phi = 2 * M_PI * k / 3.0;
        pa[3 * k] = 10 * cos(phi), pa[3 * k + 1] = 10 * sin(phi), pa[3 * k + 2] = 0;
        pf[3 * k] = 6 * cos(-phi), pf[3 * k + 1] = 6 * sin(-phi), pf[3 * k + 2] = -8;
    }
    const char *la[3] = {"A", "B", "C"};
    TEST_OK(fin_commissures_locate(ca, pa, 3, la, 1e-3, "a", sA));
    TEST_OK(fin_commissures_locate(cf, pf, 3, la, 1e-3, "f", sF));
    TEST_CHECK(fin_commissures_order(ca, sA, la, cf, sF, la, 3, NULL) == FIN_ERR_INPUT, "reverse order refused");
    fin_log_capture(0);
    fin_curve_destroy(&ca);
    fin_curve_destroy(&cf);
    fin_curve_destroy(&cr);
}


/* Fail the n-th allocation for every n through a whole TC3 loft and import: every
 * path must clean up (no block left). */
static void test_allocation_torture(void)
{
    long before = fin_alloc_live_blocks();
    fin_log_capture(1);
    int done = 0;
    for (long n = 0; n < 5000 && !done; n++) {
        fin_mesh *mesh = NULL;
        fin_alloc_fail_after(n, 0);
        int status = loft_case(3, 4.0, &mesh);
        if (status == FIN_OK) {
            fin_synth_params p;
            fin_synth_case *sc = NULL;
            fin_curve *a = NULL;
            fin_synth_params_default(3, &p);
            if (fin_synth_build(&p, &sc) == FIN_OK &&
                fin_curve_create(sc->annulus[0].points, sc->annulus[0].n, 1, "a", &a) == FIN_OK) {
                double sA[2];
                fin_loft_settings s;
                fin_loft_settings_default(&s);
                if (fin_commissures_locate(a, sc->commissures, 2, NULL, 0.1, "a", sA) == FIN_OK &&
                    fin_tags_import(mesh, a, NULL, sA, NULL, 2, 0.01, &s) == FIN_OK)
                    done = 1;
            }
            fin_curve_destroy(&a);
            fin_synth_destroy(&sc);
        }
        fin_alloc_fail_after(-1, 0);
        fin_mesh_destroy(&mesh);
        TEST_CHECK(fin_alloc_live_blocks() == before, "leak after failing allocation %ld", n);
    }
    fin_log_capture(0);
    TEST_CHECK(done, "the loft never succeeded");
}

/* Quality figures of single cells against hand values; inverted and degenerate cells refused. */
static void test_quality_figures(void)
{
    fin_mesh *mesh = NULL;
    /* a 2 x 1 rectangle: aspect 2, scaled Jacobian 1, skew 0 */
    const double rect[] = {0, 0, 0, 2, 0, 0, 2, 1, 0, 0, 1, 0};
    const int64_t q[] = {0, 1, 2, 3}, bow[] = {0, 1, 3, 2};
    TEST_OK(fin_mesh_create(&mesh));
    TEST_OK(fin_mesh_set_points(mesh, 4, rect));
    TEST_OK(fin_mesh_add_cell(mesh, FIN_CELL_QUAD, 4, q));
    fin_mesh_quality m;
    TEST_OK(fin_mesh_quality_compute(mesh, &m));
    TEST_CLOSE(m.max_aspect, 2, 1e-15, 0, "closed form");
    TEST_CLOSE(m.min_scaled_jacobian, 1, 1e-15, 0, "closed form");
    TEST_CLOSE(m.max_skew, 0, 1e-15, 0, "closed form");
    TEST_CLOSE(m.area, 2, 1e-15, 0, "closed form");
    TEST_OK(fin_mesh_quality_check(&m, 0.2, "rect"));
    fin_mesh_destroy(&mesh);
    /* a bow-tie (self-crossing) quad is inverted at two corners */
    TEST_OK(fin_mesh_create(&mesh));
    TEST_OK(fin_mesh_set_points(mesh, 4, rect));
    TEST_OK(fin_mesh_add_cell(mesh, FIN_CELL_QUAD, 4, bow));
    TEST_OK(fin_mesh_quality_compute(mesh, &m));
    fin_log_capture(1);
    TEST_CHECK(m.n_inverted == 1 && fin_mesh_quality_check(&m, 0.2, "bow.vtkhdf") == FIN_ERR_NUMERIC,
               "bow-tie refused (inverted %zu)", m.n_inverted);
    TEST_CHECK(strstr(fin_last_error(), "inverted") != NULL, "message %s", fin_last_error());
    fin_mesh_destroy(&mesh);
    /* a parallelogram with 45 deg corners: scaled Jacobian sin 45, skew cos 45 */
    const double par[] = {0, 0, 0, 1, 0, 0, 2, 1, 0, 1, 1, 0};
    TEST_OK(fin_mesh_create(&mesh));
    TEST_OK(fin_mesh_set_points(mesh, 4, par));
    TEST_OK(fin_mesh_add_cell(mesh, FIN_CELL_QUAD, 4, q));
    TEST_OK(fin_mesh_quality_compute(mesh, &m));
    TEST_CLOSE(m.min_scaled_jacobian, sqrt(0.5), 1e-15, 0, "closed form sin 45 deg");
    /* principal axes (2,0,0) and (0,2,0)+(2,0,0)... X1 = (2,0), X2 = (2,2): |cos| = 1/sqrt 2 */
    TEST_CLOSE(m.max_skew, sqrt(0.5), 1e-15, 0, "closed form cos 45 deg");
    /* degenerate: two coincident corners */
    const double deg[] = {0, 0, 0, 1, 0, 0, 1, 0, 0, 0, 1, 0};
    TEST_OK(fin_mesh_set_points(mesh, 4, deg));
    TEST_OK(fin_mesh_quality_compute(mesh, &m));
    TEST_CHECK(m.n_degenerate == 1 && fin_mesh_quality_check(&m, 0.2, "deg") == FIN_ERR_NUMERIC, "degenerate refused");
    fin_log_capture(0);
    fin_mesh_destroy(&mesh);
}

/* Sliding smoothing (off by default): on TC3 it raises the worst scaled Jacobian,
 * keeps every node on the lofted surface's boundary curves and the leaflet split. */
static void test_smoothing(void)
{
    fin_mesh *plain = NULL, *smooth = NULL;
    fin_synth_params p;
    fin_synth_case *sc = NULL;
    fin_curve *a = NULL, *f = NULL;
    TEST_OK(fin_synth_params_default(3, &p));
    TEST_OK(fin_synth_build(&p, &sc));
    double sA[2], sF[2];
    TEST_OK(tc3_curves(sc, &a, &f, sA, sF));
    fin_loft_settings s;
    fin_loft_settings_default(&s);
    TEST_OK(fin_loft_valve(a, f, sA, sF, 2, &s, &plain));
    s.smoothing_iterations = 30;
    TEST_OK(fin_loft_valve(a, f, sA, sF, 2, &s, &smooth));
    fin_mesh_quality q0, q1;
    TEST_OK(fin_mesh_quality_compute(plain, &q0));
    TEST_OK(fin_mesh_quality_compute(smooth, &q1));
    TEST_CHECK(q1.min_scaled_jacobian > q0.min_scaled_jacobian + 0.1 && q1.n_inverted == 0,
               "smoothing: %.3f -> %.3f", q0.min_scaled_jacobian, q1.min_scaled_jacobian);
    const fin_array *fe = fin_mesh_point_array(smooth, "free_edge"), *ann = fin_mesh_point_array(smooth, "annulus");
    for (size_t i = 0; i < smooth->n_points; i++) {
        double d = 0;
        if (ann->ints[i]) {
            fin_curve_project(a, smooth->points + 3 * i, NULL, &d, NULL);
            TEST_CHECK(d < 1e-9 && memcmp(smooth->points + 3 * i, plain->points + 3 * i, 3 * sizeof(double)) == 0,
                       "annulus node %zu unmoved", i);
        }
        if (fe->ints[i]) {
            fin_curve_project(f, smooth->points + 3 * i, NULL, &d, NULL);
            TEST_CHECK(d < 1e-8, "free-edge node %zu stays on its curve (%.3g mm)", i, d);
        }
    }
    const fin_array *l0 = fin_mesh_cell_array(plain, "leaflet"), *l1 = fin_mesh_cell_array(smooth, "leaflet");
    TEST_CHECK(memcmp(l0->ints, l1->ints, plain->n_cells * sizeof(int)) == 0, "same leaflet split");
    fin_mesh_destroy(&plain);
    fin_mesh_destroy(&smooth);
    fin_curve_destroy(&a);
    fin_curve_destroy(&f);
    fin_synth_destroy(&sc);
}

/* An open valve hanging as a skirt that widens downward (annulus radius 10 at z = 0,
 * free edge radius 11 at z = -10; atrium +z): its atrial face is the inner one, the one
 * the inflow touches.  Its vector area, fixed by the two circles, is pi (10^2 - 11^2)
 * along +z for inward normals, i.e. it points *down*: a vote on n . atrium (the rule
 * before session 6) turns the inner normals outward, as it did on the Texas diseased
 * valve.  Both windings must come out with every normal inward. */
static void test_orient_open_skirt(void)
{
    const int nt = 24, nz = 5;
    for (int winding = 0; winding < 2; winding++) {
        fin_mesh *m = NULL;
        TEST_OK(fin_mesh_create(&m));
        double xyz[3 * 24 * 6];
        for (int j = 0; j <= nz; j++)
            for (int i = 0; i < nt; i++) {
                double r = 10.0 + 1.0 * j / nz, z = -10.0 * j / nz, a = 2 * M_PI * i / nt;
                double *p = xyz + 3 * (j * nt + i);
                p[0] = r * cos(a);
                p[1] = r * sin(a);
                p[2] = z;
            }
        TEST_OK(fin_mesh_set_points(m, (size_t)(nt * (nz + 1)), xyz));
        for (int j = 0; j < nz; j++)
            for (int i = 0; i < nt; i++) {
                int64_t a = j * nt + i, b = j * nt + (i + 1) % nt, cc = b + nt, d = a + nt;
                int64_t q[4] = {a, b, cc, d}, r[4] = {a, d, cc, b};
                TEST_OK(fin_mesh_add_cell(m, FIN_CELL_QUAD, 4, winding ? r : q));
            }
        const double atrium[3] = {0, 0, 1};
        TEST_OK(fin_mesh_orient(m, atrium));
        int inward = 0;
        for (size_t cell = 0; cell < m->n_cells; cell++) {
            double n[3], centre[3] = {0, 0, 0};
            fin_cell_normal(m, cell, n);
            const int64_t *ids = fin_mesh_cell_points(m, cell);
            for (int k = 0; k < 4; k++)
                for (int d = 0; d < 3; d++)
                    centre[d] += 0.25 * m->points[3 * ids[k] + d];
            inward += n[0] * centre[0] + n[1] * centre[1] < 0;
        }
        TEST_CHECK(inward == (int)m->n_cells, "winding %d: %d of %zu normals point to the axis", winding, inward,
                   m->n_cells);
        fin_mesh_destroy(&m);
    }
}

TEST_MAIN(TEST(test_curve_circle), TEST(test_curve_bad_inputs), TEST(test_loft_frustum_convergence),
          TEST(test_annulus_similarity), TEST(test_quality_three_cases), TEST(test_tags),
          TEST(test_import_matches_loft), TEST(test_loft_bad_inputs),
          TEST(test_allocation_torture), TEST(test_quality_figures), TEST(test_smoothing),
          TEST(test_orient_open_skirt))
