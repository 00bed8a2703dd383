/* test_render.c: off-screen figures (render/): colormaps, analytic colours,
 * the colorbar, baseline images, determinism, bad inputs and the stage.
 *
 * The renderer is pinned to llvmpipe (GALLIUM_DRIVER, set before the first
 * context): softpipe rasterizes lines and silhouettes differently
 * (FINESSE_TEST_GALLIUM_DRIVER=softpipe runs the tests with it, to measure).
 *
 * Baselines: tests/render/baselines/<name>.png, compared by image RMSE
 * (0..255 scale) with the limit BASELINE_RMSE_LIMIT; a failing comparison
 * writes <result>.png and <result>-diff.png into the test's scratch folder
 * (kept on failure) and prints their paths.  FINESSE_UPDATE_BASELINES=1
 * rewrites the baselines (look at them before committing).
 */
#include "colormap.h"
#include "figure.h"
#include "fileio.h"
#include "log.h"
#include "markups.h"
#include "mesh.h"
#include "png_out.h"
#include "surface_io.h"
#include "test.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

/* Same Mesa build: 0 (bit-identical).  A different rasterizer moves line and
 * silhouette pixels: softpipe against these llvmpipe baselines (Debian 12,
 * Mesa 22.3) measured RMSE 2.50 (element edges), 2.10 (outline with halo,
 * overlay), 0.001 (plain surface); FINESSE_TEST_GALLIUM_DRIVER=softpipe
 * FINESSE_TEST_VERBOSE=1 repeats it.  Real changes give more: the baselines
 * shifted by 1 pixel measure 5.9-18.1, 3 % darker 6.6-7.3.  The limit sits
 * between. */
#define BASELINE_RMSE_LIMIT 4.0

static fin_renderer *renderer;

static void destroy_renderer(void)
{
    fin_renderer_destroy(&renderer);
}

static void pin_driver(void)
{
    const char *driver = getenv("FINESSE_TEST_GALLIUM_DRIVER"); /* softpipe: to measure the spread */
    setenv("GALLIUM_DRIVER", driver && *driver ? driver : "llvmpipe", 1);
    if (!renderer) {
        if (fin_renderer_create(&renderer) != FIN_OK)
            renderer = NULL;
        else
            atexit(destroy_renderer);
    }
}

/* Hemisphere z = sqrt(R^2 - x^2 - y^2) >= 0 with outward normals: a pole and
 * n_rings rings of n_seg points; triangles at the pole, quads elsewhere.
 * Point array "height" = z, cell array "cap" = 1 within 30 degrees of the pole. */
static int build_hemisphere(double R, int n_rings, int n_seg, fin_mesh **out)
{
    int status = FIN_OK;
    fin_mesh *mesh = NULL;
    size_t n = 1 + (size_t)n_rings * (size_t)n_seg;
    double *xyz = fin_malloc(3 * n * sizeof *xyz);
    if (!xyz)
        return FIN_ERR_MEMORY;
    xyz[0] = 0, xyz[1] = 0, xyz[2] = R;
    for (int i = 1; i <= n_rings; i++)
        for (int j = 0; j < n_seg; j++) {
            double theta = (M_PI / 2) * i / n_rings, phi = 2 * M_PI * j / n_seg;
            double *p = xyz + 3 * (1 + (size_t)(i - 1) * (size_t)n_seg + (size_t)j);
            p[0] = R * sin(theta) * cos(phi);
            p[1] = R * sin(theta) * sin(phi);
            p[2] = i == n_rings ? 0.0 : R * cos(theta);
        }
    FIN_TRY(fin_mesh_create(&mesh));
    FIN_TRY(fin_mesh_set_points(mesh, n, xyz));
    for (int j = 0; j < n_seg; j++) {
        int64_t t[3] = {0, 1 + j, 1 + (j + 1) % n_seg};
        FIN_TRY(fin_mesh_add_cell(mesh, FIN_CELL_TRIANGLE, 3, t));
    }
    for (int i = 1; i < n_rings; i++)
        for (int j = 0; j < n_seg; j++) {
            int64_t a = 1 + (int64_t)(i - 1) * n_seg, b = a + n_seg;
            int64_t q[4] = {a + j, b + j, b + (j + 1) % n_seg, a + (j + 1) % n_seg};
            FIN_TRY(fin_mesh_add_cell(mesh, FIN_CELL_QUAD, 4, q));
        }
    fin_array *h, *cap;
    FIN_TRY(fin_mesh_add_point_array(mesh, "height", FIN_ARRAY_REAL, 1, &h));
    for (size_t p = 0; p < n; p++)
        h->reals[p] = xyz[3 * p + 2];
    FIN_TRY(fin_mesh_add_cell_array(mesh, "cap", FIN_ARRAY_INT, 1, &cap));
    for (size_t c = 0; c < mesh->n_cells; c++) {
        const int64_t *p = fin_mesh_cell_points(mesh, c);
        cap->ints[c] = xyz[3 * p[1] + 2] > R * cos(M_PI / 6);
    }
    *out = mesh;
    mesh = NULL;
cleanup:
    fin_free(xyz);
    fin_mesh_destroy(&mesh);
    return status;
}

/* Plane z = 0 over [-1, 1]^2, n x n quads (normals +z); point array "x",
 * cell array "checker" (0/1), point array "flow" (vector (x, y, 0)). */
static int build_plane(int n, fin_mesh **out)
{
    int status = FIN_OK;
    fin_mesh *mesh = NULL;
    size_t np = (size_t)(n + 1) * (size_t)(n + 1);
    double *xyz = fin_malloc(3 * np * sizeof *xyz);
    if (!xyz)
        return FIN_ERR_MEMORY;
    for (int j = 0; j <= n; j++)
        for (int i = 0; i <= n; i++) {
            double *p = xyz + 3 * ((size_t)j * (size_t)(n + 1) + (size_t)i);
            p[0] = -1.0 + 2.0 * i / n;
            p[1] = -1.0 + 2.0 * j / n;
            p[2] = 0.0;
        }
    FIN_TRY(fin_mesh_create(&mesh));
    FIN_TRY(fin_mesh_set_points(mesh, np, xyz));
    for (int j = 0; j < n; j++)
        for (int i = 0; i < n; i++) {
            int64_t a = (int64_t)j * (n + 1) + i;
            int64_t q[4] = {a, a + 1, a + n + 2, a + n + 1};
            FIN_TRY(fin_mesh_add_cell(mesh, FIN_CELL_QUAD, 4, q));
        }
    fin_array *fx, *checker, *flow;
    FIN_TRY(fin_mesh_add_point_array(mesh, "x", FIN_ARRAY_REAL, 1, &fx));
    FIN_TRY(fin_mesh_add_point_array(mesh, "flow", FIN_ARRAY_REAL, 3, &flow));
    for (size_t p = 0; p < np; p++) {
        fx->reals[p] = xyz[3 * p];
        flow->reals[3 * p] = xyz[3 * p];
        flow->reals[3 * p + 1] = xyz[3 * p + 1];
    }
    FIN_TRY(fin_mesh_add_cell_array(mesh, "checker", FIN_ARRAY_INT, 1, &checker));
    for (int j = 0; j < n; j++)
        for (int i = 0; i < n; i++)
            checker->ints[j * n + i] = (i + j) % 2;
    *out = mesh;
    mesh = NULL;
cleanup:
    fin_free(xyz);
    fin_mesh_destroy(&mesh);
    return status;
}

static const unsigned char *pixel(const fin_image *image, int x, int y)
{
    return image->rgb + 3 * ((size_t)y * (size_t)image->width + (size_t)x);
}

static int max_channel_diff(const unsigned char *a, const double *b)
{
    int worst = 0;
    for (int c = 0; c < 3; c++) {
        int d = (int)lround(fabs(a[c] - b[c]));
        if (d > worst)
            worst = d;
    }
    return worst;
}

/* The tables reproduce the published colours. */
static void test_colormap_tables(void)
{
    /* viridis: #440154 (first), #21918c (entry 128), #fde725 (last), as published
     * with matplotlib; our table is regenerated from the design curve, so allow
     * 1 level of rounding difference. */
    const unsigned char (*v)[3] = fin_colormap_table(FIN_COLORMAP_VIRIDIS);
    const int ref[3][4] = {{0, 0x44, 0x01, 0x54}, {128, 0x21, 0x91, 0x8c}, {255, 0xfd, 0xe7, 0x25}};
    for (int i = 0; i < 3; i++)
        for (int c = 0; c < 3; c++)
            TEST_CHECK(abs(v[ref[i][0]][c] - ref[i][c + 1]) <= 1, "viridis[%d][%d] = %d, published %d",
                       ref[i][0], c, v[ref[i][0]][c], ref[i][c + 1]);
    /* Moreland cool-warm: ends exact, mid-point (221, 221, 221) per Moreland 2009, +-1 */
    const unsigned char (*d)[3] = fin_colormap_table(FIN_COLORMAP_DIVERGING);
    TEST_CHECK(d[0][0] == 59 && d[0][1] == 76 && d[0][2] == 192, "diverging low end");
    TEST_CHECK(d[255][0] == 180 && d[255][1] == 4 && d[255][2] == 38, "diverging high end");
    for (int c = 0; c < 3; c++)
        TEST_CHECK(abs(d[127][c] - 221) <= 2 && abs(d[128][c] - 221) <= 2, "diverging white middle");
    /* viridis lightness rises monotonically: green + red channel sum as a proxy */
    for (int i = 1; i < 256; i++)
        TEST_CHECK(v[i][1] >= v[i - 1][1], "viridis green channel non-decreasing at %d", i);
    unsigned char rgb[3];
    fin_colormap_lookup(FIN_COLORMAP_VIRIDIS, 0.5 / 255.0, rgb); /* half-way between entries 0 and 1 */
    TEST_CHECK(abs(rgb[2] - (v[0][2] + v[1][2]) / 2) <= 1, "lookup interpolates");
    fin_colormap_lookup(FIN_COLORMAP_VIRIDIS, 2.0, rgb);
    TEST_CHECK(rgb[0] == v[255][0], "lookup clamps");
    enum fin_colormap_id id;
    fin_log_capture(1);
    TEST_CHECK(fin_colormap_parse("jet", &id) == FIN_ERR_USAGE, "jet is refused");
    fin_log_capture(0);
}

static void test_ticks(void)
{
    double t[32];
    int decimals;
    size_t n = fin_render_ticks(0.0, 1.0, t, 32, &decimals);
    TEST_CHECK(n == 6 && t[0] == 0.0 && fabs(t[5] - 1.0) < 1e-12 && decimals == 1,
               "0..1: 6 ticks 0, 0.2, .. 1 with 1 decimal (got %zu, %d)", n, decimals);
    n = fin_render_ticks(-0.013, 0.27, t, 32, &decimals);
    TEST_CHECK(n >= 4 && n <= 8 && t[0] >= -0.013 && t[n - 1] <= 0.27, "ticks inside the range");
    n = fin_render_ticks(1.0, 1.0, t, 32, &decimals);
    TEST_CHECK(n == 0, "empty range has no ticks");
}

/* Height on a hemisphere seen from the pole (atrial view: the boundary circle
 * is the annulus, FE normals point outward = +z): every pixel's colour is
 * viridis(h/R) * (ambient + diffuse * h/R) with h = sqrt(R^2 - rho^2).
 * Both the colormap coordinate (z) and the headlight term (n.v = z/R) are
 * linear in z, so Gouraud shading and texture interpolation reproduce them on
 * the flat facets; the facet sag (R dtheta^2/8 = 1.3e-4 R) is < 0.1 level.
 * Tolerance 3 levels: 8-bit rounding of the lit colour, of the texture filter
 * weights and of the modulation (1 each), the 2x2 box filter over a gradient. */
static void test_hemisphere_colours(void)
{
    pin_driver();
    TEST_CHECK(renderer, "renderer");
    fin_mesh *mesh = NULL;
    fin_image *image = NULL;
    fin_render_info info;
    const double R = 10.0;
    TEST_OK(build_hemisphere(R, 48, 192, &mesh));
    fin_render_options o;
    fin_render_options_default(&o);
    o.field = "height";
    o.width = 640;
    o.height = 480;
    TEST_OK(fin_render_figure(renderer, mesh, &o, &image, &info));
    TEST_CLOSE(info.annulus_normal[2], 1.0, 1e-12, 0, "boundary circle in z = 0, atrium on +z");
    TEST_CLOSE(info.range_min, 0.0, 1e-12, 0, "automatic range = min height");
    TEST_CLOSE(info.range_max, R, 1e-12, 0, "automatic range = max height");
    const fin_render_panel *p = &info.panels[0];
    const fin_gl_camera *c = &p->camera;
    int checked = 0, worst = 0;
    for (int k = 0; k < 40; k++) {
        double frac = 0.8 * k / 39.0, alpha = 2.399963 * k; /* spiral of radii up to 0.8 R */
        double want[3] = {frac * R * cos(alpha), frac * R * sin(alpha), 0.0};
        double px, py;
        fin_render_project(p, want, &px, &py);
        int ix = (int)floor(px), iy = (int)floor(py);
        /* the world point under the centre of that pixel */
        double dx = (ix + 0.5 - (p->x + 0.5 * p->width)) / p->pixels_per_mm;
        double dy = -((iy + 0.5) - (p->y + 0.5 * p->height)) / p->pixels_per_mm;
        double wx = c->center[0] + dx * c->right[0] + dy * c->up[0];
        double wy = c->center[1] + dx * c->right[1] + dy * c->up[1];
        double h = sqrt(R * R - wx * wx - wy * wy);
        unsigned char cm[3];
        fin_colormap_lookup(FIN_COLORMAP_VIRIDIS, h / R, cm);
        double light = FIN_GL_AMBIENT + FIN_GL_DIFFUSE * h / R, expect[3];
        for (int ch = 0; ch < 3; ch++)
            expect[ch] = cm[ch] * light;
        int d = max_channel_diff(pixel(image, ix, iy), expect);
        if (d > worst)
            worst = d;
        TEST_CHECK(d <= 3, "pixel (%d, %d) at rho = %.3f R: (%d, %d, %d), expected (%.1f, %.1f, %.1f)",
                   ix, iy, frac, pixel(image, ix, iy)[0], pixel(image, ix, iy)[1],
                   pixel(image, ix, iy)[2], expect[0], expect[1], expect[2]);
        checked++;
    }
    TEST_CHECK(checked == 40 && worst <= 3, "checked %d pixels", checked);
    /* outside the hemisphere: background */
    double far[3] = {0.0, 1.2 * R, 0.0}, px, py;
    fin_render_project(p, far, &px, &py);
    if (px >= p->x && px < p->x + p->width && py >= p->y && py < p->y + p->height) {
        const unsigned char *bg = pixel(image, (int)px, (int)py);
        TEST_CHECK(bg[0] == 255 && bg[1] == 255 && bg[2] == 255, "background is white");
    }
    fin_image_destroy(&image);
    fin_mesh_destroy(&mesh);
}

/* A fixed range on a plane facing the viewer (lighting factor exactly 1):
 * colorbar ends are the colormap ends, tick marks sit at their values, a cell
 * field is flat per cell, a vector field is shown by its magnitude. */
static void test_colorbar_and_cell_field(void)
{
    pin_driver();
    TEST_CHECK(renderer, "renderer");
    fin_mesh *mesh = NULL;
    fin_image *image = NULL;
    fin_render_info info;
    TEST_OK(build_plane(8, &mesh));
    fin_render_options o;
    fin_render_options_default(&o);
    o.field = "checker";
    o.width = 640;
    o.height = 480;
    o.fixed_range = 1;
    o.range_min = 0.0;
    o.range_max = 1.0;
    TEST_OK(fin_render_figure(renderer, mesh, &o, &image, &info));
    TEST_CHECK(info.field_is_cell, "checker is a cell field");
    TEST_CHECK(info.has_colorbar && info.n_ticks == 6, "colorbar with 6 ticks, got %zu", info.n_ticks);
    const unsigned char (*v)[3] = fin_colormap_table(FIN_COLORMAP_VIRIDIS);
    double top[3] = {v[255][0], v[255][1], v[255][2]}, low[3] = {v[0][0], v[0][1], v[0][2]};
    int cx = info.colorbar_x + info.colorbar_width / 2;
    /* ends of the bar: exactly the colormap ends (the bar is drawn in 2D, no lighting) */
    TEST_CHECK(max_channel_diff(pixel(image, cx, info.colorbar_y), top) == 0, "top of the bar = viridis(1)");
    TEST_CHECK(max_channel_diff(pixel(image, cx, info.colorbar_y + info.colorbar_height - 1), low) == 0,
               "bottom of the bar = viridis(0)");
    /* ticks 0, 0.2, .., 1: the end ticks sit on the bar's end rows */
    TEST_CHECK(info.ticks[0] == 0.0 && fabs(info.ticks[5] - 1.0) < 1e-12, "end ticks are the range");
    const unsigned char *end_tick = pixel(image, info.colorbar_x + info.colorbar_width + 2, info.colorbar_y);
    TEST_CHECK(end_tick[0] < 80, "tick mark for 1.0 on the top row of the bar");
    end_tick = pixel(image, info.colorbar_x + info.colorbar_width + 2,
                     info.colorbar_y + info.colorbar_height - 1);
    TEST_CHECK(end_tick[0] < 80, "tick mark for 0.0 on the bottom row of the bar");
    /* a tick mark beside the bar at its value 0.6 (dark pixel right of the bar) */
    int ty = info.colorbar_y + (info.colorbar_height - 1) - (int)lround(0.6 * (info.colorbar_height - 1));
    const unsigned char *tick = pixel(image, info.colorbar_x + info.colorbar_width + 2, ty);
    TEST_CHECK(tick[0] < 80, "tick mark for 0.6 at row %d (value %d)", ty, tick[0]);
    /* cell centres: exact colours (facing the headlight: factor 1; 1 level for rounding) */
    const fin_render_panel *p = &info.panels[0];
    for (int j = 0; j < 8; j++)
        for (int i = 0; i < 8; i++) {
            double centre[3] = {-1.0 + (2 * i + 1) / 8.0, -1.0 + (2 * j + 1) / 8.0, 0.0}, px, py;
            fin_render_project(p, centre, &px, &py);
            const double *want = (i + j) % 2 ? top : low;
            TEST_CHECK(max_channel_diff(pixel(image, (int)px, (int)py), want) <= 1,
                       "cell (%d, %d) colour", i, j);
        }
    fin_image_destroy(&image);
    /* vector magnitude: |(x, y, 0)| = sqrt(2) at the corner (1, 1) area, 0 at the centre */
    o.field = "flow";
    o.fixed_range = 0;
    TEST_OK(fin_render_figure(renderer, mesh, &o, &image, &info));
    TEST_CLOSE(info.range_max, sqrt(2.0), 1e-12, 0, "magnitude of (1, 1, 0)");
    TEST_CLOSE(info.range_min, 0.0, 1e-12, 0, "magnitude at the centre");
    double centre[3] = {0, 0, 0}, px, py;
    fin_render_project(&info.panels[0], centre, &px, &py);
    /* the centre pixel covers |r| <= 0.5 px: value ~ 0.5/ppm mm -> colour within 2 levels of viridis(0) */
    TEST_CHECK(max_channel_diff(pixel(image, (int)px, (int)py), low) <= 3, "centre is the low end");
    fin_image_destroy(&image);
    fin_mesh_destroy(&mesh);
}

/* Non-finite point values: the triangles that touch one are drawn grey (0.55 of
 * white: 140 on a plane facing the headlight, lighting factor 1), the others
 * keep their colour (the indexed surface shares its points with them, so this
 * also checks that the grey triangles and the coloured ones are told apart
 * per triangle, not per point).  Plane 8x8 over [-1, 1]^2, field "x" with NaN
 * where x > 0.3 (points at x = 0.5, 0.75, 1); fixed range -1:1.  Tolerance:
 * 1 level for the grey (rounding of 0.55 * 255 = 140.25), 3 for the colours
 * (as in test_hemisphere_colours: texture filter, modulation, box filter). */
static void test_nonfinite_values(void)
{
    pin_driver();
    TEST_CHECK(renderer, "renderer");
    fin_mesh *mesh = NULL;
    fin_image *image = NULL;
    fin_render_info info;
    TEST_OK(build_plane(8, &mesh));
    fin_array *fx = fin_mesh_point_array(mesh, "x");
    size_t n_nan = 0;
    for (size_t p = 0; p < mesh->n_points; p++)
        if (fx->reals[p] > 0.3) {
            fx->reals[p] = NAN;
            n_nan++;
        }
    fin_render_options o;
    fin_render_options_default(&o);
    o.field = "x";
    o.width = 640;
    o.height = 480;
    o.fixed_range = 1;
    o.range_min = -1.0;
    o.range_max = 1.0;
    TEST_OK(fin_render_figure(renderer, mesh, &o, &image, &info));
    TEST_CHECK(info.n_nan == n_nan && n_nan == 27, "%zu non-finite points counted, %zu set", info.n_nan, n_nan);
    const fin_render_panel *p = &info.panels[0];
    /* cell centres: x = -0.875 + 0.25 i; cell i spans x = -1 + 0.25 i .. -0.75 + 0.25 i, so
     * cells i >= 5 touch x = 0.5 (NaN): grey; i <= 4 coloured */
    for (int i = 0; i < 8; i++) {
        double centre[3] = {-0.875 + 0.25 * i, 0.125, 0.0}, px, py;
        fin_render_project(p, centre, &px, &py);
        const unsigned char *got = pixel(image, (int)floor(px), (int)floor(py));
        if (i >= 5) {
            double grey[3] = {140.25, 140.25, 140.25};
            TEST_CHECK(max_channel_diff(got, grey) <= 1, "cell %d (touches NaN): (%d, %d, %d), expected grey 140",
                       i, got[0], got[1], got[2]);
        } else {
            unsigned char cm[3];
            fin_colormap_lookup(FIN_COLORMAP_VIRIDIS, (centre[0] + 1.0) / 2.0, cm);
            double want[3] = {cm[0], cm[1], cm[2]};
            TEST_CHECK(max_channel_diff(got, want) <= 3, "cell %d: (%d, %d, %d), expected viridis(%.3f) = (%d, %d, %d)",
                       i, got[0], got[1], got[2], (centre[0] + 1.0) / 2.0, cm[0], cm[1], cm[2]);
        }
    }
    fin_image_destroy(&image);
    fin_mesh_destroy(&mesh);
}

/* Render a named scene for the baseline comparisons. */
static int render_scene(const char *name, fin_image **image)
{
    fin_mesh *mesh = NULL, *target = NULL;
    int status = FIN_OK;
    fin_render_options o;
    fin_render_options_default(&o);
    o.width = 640;
    o.height = 480;
    static const char *const cap[] = {"cap"};
    if (strcmp(name, "hemisphere_edges") == 0) {
        FIN_TRY(build_hemisphere(10.0, 12, 32, &mesh));
        o.field = "height";
        o.edges = 1;
        o.title = "Height on a hemisphere";
        o.view = FIN_VIEW_SIDE;
    } else if (strcmp(name, "hemisphere_all") == 0) {
        FIN_TRY(build_hemisphere(10.0, 24, 64, &mesh));
        FIN_TRY(build_plane(4, &target));
        for (size_t i = 0; i < 3 * target->n_points; i++)
            target->points[i] *= i % 3 == 2 ? 0.0 : 12.0;
        for (size_t i = 0; i < target->n_points; i++)
            target->points[3 * i + 2] = 5.0;
        o.field = "height";
        o.view = FIN_VIEW_ALL;
        o.outlines = cap;
        o.n_outlines = 1;
        o.target = target;
        o.colormap = FIN_COLORMAP_DIVERGING;
        o.title = "All views, target at z = 5 mm";
        o.unit = "mm";
    } else { /* "plain": no field, no text: nothing but the shaded surface */
        FIN_TRY(build_hemisphere(10.0, 24, 64, &mesh));
        o.view = FIN_VIEW_SIDE2;
    }
    FIN_TRY(fin_render_figure(renderer, mesh, &o, image, NULL));
cleanup:
    fin_mesh_destroy(&mesh);
    fin_mesh_destroy(&target);
    return status;
}

/* Compare @p image with tests/render/baselines/<name>.png.  Over the limit (or
 * unreadable): write <dir>/<name>.png (the result) and <dir>/<name>-diff.png
 * (white where equal, darker with the difference) and append a line to @p report.
 * Returns the RMSE (1e9 when the comparison could not be made). */
static double compare_baseline(const char *name, const fin_image *image, const char *dir, char *report,
                               size_t report_size)
{
    fin_image *base = NULL, *diff = NULL;
    char path[512], result[1024], diff_path[1024];
    snprintf(path, sizeof path, "tests/render/baselines/%s.png", name);
    int status = fin_png_read(path, &base);
    double rmse = 1e9;
    if (status == FIN_OK)
        status = fin_image_rmse(image, base, &rmse, &diff);
    if (status != FIN_OK || rmse > BASELINE_RMSE_LIMIT) {
        snprintf(result, sizeof result, "%s/%s.png", dir, name);
        snprintf(diff_path, sizeof diff_path, "%s/%s-diff.png", dir, name);
        fin_png_write(image, result, NULL);
        if (diff)
            fin_png_write(diff, diff_path, NULL);
        size_t used = strlen(report);
        snprintf(report + used, report_size - used, "\n  %s: RMSE %.3f > %.1f%s%s; result %s, diff %s", name,
                 rmse, BASELINE_RMSE_LIMIT, status ? ": " : "", status ? fin_last_error() : "", result,
                 diff ? diff_path : "(none)");
    }
    fin_image_destroy(&base);
    fin_image_destroy(&diff);
    return rmse;
}

static void test_baselines(void)
{
    pin_driver();
    TEST_CHECK(renderer, "renderer");
    const char *names[] = {"hemisphere_edges", "hemisphere_all", "plain"};
    const char *update = getenv("FINESSE_UPDATE_BASELINES");
    const char *dir = test_tmp_dir();
    char report[8192] = "";
    for (int i = 0; i < 3; i++) {
        fin_image *image = NULL;
        char path[512];
        snprintf(path, sizeof path, "tests/render/baselines/%s.png", names[i]);
        TEST_OK(render_scene(names[i], &image));
        if (update && strcmp(update, "1") == 0) {
            TEST_OK(fin_png_write(image, path, NULL));
            fin_image_destroy(&image);
            continue;
        }
        if (!test_file_exists(path))
            fin_image_destroy(&image);
        TEST_CHECK(test_file_exists(path), "baseline %s is missing (FINESSE_UPDATE_BASELINES=1 writes it)",
                   path);
        double rmse = compare_baseline(names[i], image, dir, report, sizeof report);
        if (getenv("FINESSE_TEST_VERBOSE"))
            printf("note: baseline %s: RMSE %.3f\n", names[i], rmse);
        fin_image_destroy(&image);
    }
    TEST_CHECK(report[0] == '\0', "baseline comparisons failed:%s", report);
}

/* The comparison catches real changes and leaves its evidence: the "plain"
 * figure 3 % darker, and shifted right by 1 pixel, each exceed the limit (the
 * measured 6.6-7.3 and 5.9-18.1 of the note at BASELINE_RMSE_LIMIT), and the
 * failed comparison wrote the result and its diff image next to each other,
 * the diff white where equal. */
static void test_baseline_failure_writes_diff(void)
{
    pin_driver();
    TEST_CHECK(renderer, "renderer");
    if (!test_file_exists("tests/render/baselines/plain.png")) {
        test_skip("tests/render/baselines/plain.png missing");
        return;
    }
    fin_image *image = NULL, *shifted = NULL, *written = NULL, *diff = NULL;
    TEST_OK(render_scene("plain", &image));
    TEST_OK(fin_image_create(image->width, image->height, NULL, &shifted));
    for (int y = 0; y < image->height; y++)
        memcpy(shifted->rgb + 3 * ((size_t)y * (size_t)image->width + 1),
               image->rgb + 3 * (size_t)y * (size_t)image->width, 3 * (size_t)(image->width - 1));
    size_t n = 3 * (size_t)image->width * (size_t)image->height;
    for (size_t i = 0; i < n; i++)
        image->rgb[i] = (unsigned char)lround(0.97 * image->rgb[i]);
    const char *dir = test_tmp_dir();
    char report[4096] = "", result[1024], diff_path[1024];
    double dark = compare_baseline("plain", image, dir, report, sizeof report);
    TEST_CHECK(dark > BASELINE_RMSE_LIMIT && dark < 1e9, "3 %% darker: RMSE %.3f, limit %.1f", dark,
               BASELINE_RMSE_LIMIT);
    snprintf(result, sizeof result, "%s/plain.png", dir);
    snprintf(diff_path, sizeof diff_path, "%s/plain-diff.png", dir);
    TEST_OK(fin_png_read(result, &written));
    TEST_OK(fin_png_read(diff_path, &diff));
    TEST_CHECK(written->width == image->width && memcmp(written->rgb, image->rgb, n) == 0,
               "the result next to the diff is the compared image");
    TEST_CHECK(diff->width == image->width && diff->height == image->height, "diff %dx%d", diff->width,
               diff->height);
    /* the background pixel (0, 0): 255 in the baseline, lround(0.97 * 255) = 247 here;
     * the diff shows 255 - 4 |difference| (fin_image_rmse) */
    TEST_CHECK(diff->rgb[0] == 255 - 4 * 8, "diff at (0, 0): %d, expected 223", diff->rgb[0]);
    TEST_CHECK(strstr(report, diff_path) != NULL, "the report names the diff: %s", report);
    const char *dir2 = test_tmp_dir();
    report[0] = '\0';
    double moved = compare_baseline("plain", shifted, dir2, report, sizeof report);
    TEST_CHECK(moved > BASELINE_RMSE_LIMIT && moved < 1e9, "shifted 1 px: RMSE %.3f, limit %.1f", moved,
               BASELINE_RMSE_LIMIT);
    fin_image_destroy(&diff);
    snprintf(diff_path, sizeof diff_path, "%s/plain-diff.png", dir2);
    TEST_OK(fin_png_read(diff_path, &diff));
    TEST_CHECK(diff->rgb[0] == 255 && diff->rgb[1] == 255 && diff->rgb[2] == 255,
               "shifted: the diff is white where both are background");
    fin_image_destroy(&image);
    fin_image_destroy(&shifted);
    fin_image_destroy(&written);
    fin_image_destroy(&diff);
}

/* Same input, same bytes (two renders through the same renderer and a fresh one). */
static void test_deterministic(void)
{
    pin_driver();
    TEST_CHECK(renderer, "renderer");
    char a[512], b[512];
    snprintf(a, sizeof a, "%s/a.png", test_tmp_dir());
    snprintf(b, sizeof b, "%s/b.png", test_tmp_dir());
    fin_image *image = NULL;
    TEST_OK(render_scene("hemisphere_all", &image));
    TEST_OK(fin_png_write(image, a, NULL));
    fin_image_destroy(&image);
    fin_renderer *fresh = NULL;
    TEST_OK(fin_renderer_create(&fresh));
    fin_renderer *saved = renderer;
    renderer = fresh;
    int status = render_scene("hemisphere_all", &image);
    renderer = saved;
    fin_renderer_destroy(&fresh);
    TEST_OK(status);
    TEST_OK(fin_png_write(image, b, NULL));
    fin_image_destroy(&image);
    char *da = NULL, *db = NULL;
    size_t na = 0, nb = 0;
    TEST_OK(fin_file_read_all(a, &da, &na));
    TEST_OK(fin_file_read_all(b, &db, &nb));
    int same = na == nb && memcmp(da, db, na) == 0;
    fin_free(da);
    fin_free(db);
    TEST_CHECK(same, "two renders of the same scene differ (%zu and %zu bytes)", na, nb);
}

/* Deformed by default when a displacement exists; --reference draws X.  The
 * plane z = 0 with u_z = 2 (1 - x^2)(1 - y^2) keeps its boundary (the annulus
 * plane stays z = 0, atrium +z) and bulges 2 mm to the atrium: in the side
 * view the dome is drawn above the flat edge-on line, and only when deformed. */
static void test_deformed(void)
{
    pin_driver();
    TEST_CHECK(renderer, "renderer");
    fin_mesh *mesh = NULL;
    fin_image *image = NULL;
    fin_render_info info;
    TEST_OK(build_plane(16, &mesh));
    fin_array *u;
    TEST_OK(fin_mesh_add_point_array(mesh, "displacement", FIN_ARRAY_REAL, 3, &u));
    for (size_t p = 0; p < mesh->n_points; p++) {
        double x = mesh->points[3 * p], y = mesh->points[3 * p + 1];
        u->reals[3 * p + 2] = 2.0 * (1 - x * x) * (1 - y * y);
    }
    fin_render_options o;
    fin_render_options_default(&o);
    o.width = 300;
    o.height = 200;
    o.view = FIN_VIEW_SIDE2;
    o.field = "displacement";
    TEST_OK(fin_render_figure(renderer, mesh, &o, &image, &info));
    TEST_CHECK(info.deformed == 1, "deformed by default");
    TEST_CLOSE(info.range_max, 2.0, 1e-12, 0, "|u| at the centre");
    TEST_CLOSE(info.annulus_normal[2], 1.0, 1e-12, 0, "the boundary stays in z = 0");
    const fin_render_panel *panel = &info.panels[0];
    double apex[3] = {0.0, 0.0, 2.0}, edge[3] = {0.0, 0.0, 0.0}, ax, ay, ex, ey;
    fin_render_project(panel, apex, &ax, &ay);
    fin_render_project(panel, edge, &ex, &ey);
    TEST_CHECK(ay < ey - 20, "apex above the boundary line: rows %.1f and %.1f", ay, ey);
    int row = (int)(0.5 * (ay + ey)), col = (int)ax; /* half way up the dome */
    const unsigned char *dome = pixel(image, col, row);
    TEST_CHECK(dome[0] < 250 || dome[1] < 250, "the dome is drawn at (%d, %d)", col, row);
    fin_image_destroy(&image);
    o.deformed = 0;
    TEST_OK(fin_render_figure(renderer, mesh, &o, &image, &info));
    TEST_CHECK(info.deformed == 0, "--reference draws X");
    /* the flat plane seen edge-on leaves the dome's place empty (same camera fit differs:
     * project again with this figure's camera) */
    fin_render_project(&info.panels[0], apex, &ax, &ay);
    fin_render_project(&info.panels[0], edge, &ex, &ey);
    row = (int)(0.5 * (ay + ey));
    if (row >= 0 && row < image->height && (int)ax >= 0 && (int)ax < image->width) {
        const unsigned char *empty = pixel(image, (int)ax, row);
        TEST_CHECK(empty[0] == 255 && empty[1] == 255 && empty[2] == 255, "reference: nothing above the plane");
    }
    fin_image_destroy(&image);
    fin_mesh_destroy(&mesh);
}

/* A result drawn deformed keeps the atrium of its reference: a cup hanging below its
 * annulus ring (z = 0; the ventricle below, the atrium +z) whose displacement turns it
 * inside out above the ring, as closed leaflets billow toward the atrium.  The normal
 * must stay +z (it followed the drawn state before, and the side views came out upside
 * down for a closed TC2). */
static void test_deformed_keeps_atrium(void)
{
    pin_driver();
    TEST_CHECK(renderer, "renderer");
    fin_mesh *mesh = NULL;
    fin_image *image = NULL;
    fin_render_info info;
    TEST_OK(build_hemisphere(5.0, 6, 24, &mesh));
    fin_array *ring, *u;
    TEST_OK(fin_mesh_add_point_array(mesh, "annulus", FIN_ARRAY_INT, 1, &ring));
    TEST_OK(fin_mesh_add_point_array(mesh, "displacement", FIN_ARRAY_REAL, 3, &u));
    for (size_t p = 0; p < mesh->n_points; p++) {
        double *x = mesh->points + 3 * p;
        x[2] = -x[2]; /* the cup hangs below the ring */
        ring->ints[p] = x[2] == 0.0;
        u->reals[3 * p + 2] = -2.0 * x[2]; /* drawn: mirrored above it */
    }
    fin_render_options o;
    fin_render_options_default(&o);
    o.width = 200;
    o.height = 150;
    o.view = FIN_VIEW_SIDE;
    TEST_OK(fin_render_figure(renderer, mesh, &o, &image, &info));
    TEST_CHECK(info.deformed == 1, "drawn deformed");
    /* the ring is exactly z = 0 and the orientation a sign: exact up to round-off */
    TEST_CLOSE(info.annulus_normal[2], 1.0, 1e-12, 0, "atrium on +z, from the reference cup");
    fin_image_destroy(&image);
    fin_mesh_destroy(&mesh);
}

static void test_bad_inputs(void)
{
    pin_driver();
    TEST_CHECK(renderer, "renderer");
    fin_mesh *mesh = NULL, *empty = NULL;
    fin_image *image = NULL;
    TEST_OK(build_plane(2, &mesh));
    fin_render_options o;
    fin_render_options_default(&o);
    o.width = 200;
    o.height = 150;
    fin_log_capture(1);
    o.field = "strain";
    int status = fin_render_figure(renderer, mesh, &o, &image, NULL);
    TEST_CHECK(status == FIN_ERR_USAGE && strstr(fin_last_error(), "'strain'") &&
                   strstr(fin_last_error(), "checker (cell)"),
               "missing field: %d %s", status, fin_last_error());
    o.field = NULL;
    o.width = 0;
    status = fin_render_figure(renderer, mesh, &o, &image, NULL);
    TEST_CHECK(status == FIN_ERR_USAGE && strstr(fin_last_error(), "0x150"), "size 0: %s",
               fin_last_error());
    o.width = 200;
    o.fixed_range = 1;
    o.range_min = 1.0;
    o.range_max = 1.0;
    status = fin_render_figure(renderer, mesh, &o, &image, NULL);
    TEST_CHECK(status == FIN_ERR_USAGE, "empty range refused: %s", fin_last_error());
    o.fixed_range = 0;
    static const char *const nope[] = {"belly"};
    o.outlines = nope;
    o.n_outlines = 1;
    status = fin_render_figure(renderer, mesh, &o, &image, NULL);
    TEST_CHECK(status == FIN_ERR_USAGE && strstr(fin_last_error(), "belly"), "missing tag: %s",
               fin_last_error());
    o.n_outlines = 0;
    o.deformed = 1;
    status = fin_render_figure(renderer, mesh, &o, &image, NULL);
    TEST_CHECK(status == FIN_ERR_USAGE && strstr(fin_last_error(), "displacement"),
               "--deformed without displacement: %s", fin_last_error());
    o.deformed = -1;
    TEST_OK(fin_mesh_create(&empty));
    status = fin_render_figure(renderer, empty, &o, &image, NULL);
    TEST_CHECK(status == FIN_ERR_INPUT && strstr(fin_last_error(), "nothing to draw"), "empty mesh: %s",
               fin_last_error());
    TEST_CHECK(image == NULL, "no image on failure");
    /* unwritable output: a folder that does not exist */
    TEST_OK(fin_render_figure(renderer, mesh, &o, &image, NULL));
    status = fin_png_write(image, "/nonexistent-folder/figure.png", NULL);
    TEST_CHECK(status == FIN_ERR_IO && strstr(fin_last_error(), "/nonexistent-folder"),
               "unwritable: %d %s", status, fin_last_error());
    fin_log_capture(0);
    fin_image_destroy(&image);
    fin_mesh_destroy(&mesh);
    fin_mesh_destroy(&empty);
}

/* One try of the torture: a figure with the shared renderer, then the image freed. */
struct figure_try {
    const fin_mesh *mesh;
    const fin_render_options *options;
};

static int render_and_free(void *context)
{
    const struct figure_try *t = context;
    fin_image *image = NULL;
    int status = fin_render_figure(renderer, t->mesh, t->options, &image, NULL);
    fin_image_destroy(&image);
    return status;
}

/* The target overlay where the target lies on the surface (a good fit: another
 * triangulation of the same plane, 0.01 mm off, crossing nothing but within a
 * pixel's depth) leaves the image as without it -- no stripes of the overlay
 * through the surface -- and lifted 0.2 mm toward the viewer (10 px widths here,
 * beyond gl_scene.c's 3 px offset) it is blended over the surface. */
static void test_overlay_on_surface(void)
{
    pin_driver();
    TEST_CHECK(renderer, "renderer");
    fin_mesh *mesh = NULL, *target = NULL;
    fin_image *bare = NULL, *on = NULL, *lifted = NULL;
    TEST_OK(build_plane(8, &mesh));
    TEST_OK(build_plane(5, &target)); /* another triangulation of the same square */
    for (size_t i = 0; i < target->n_points; i++)
        target->points[3 * i + 2] = 0.01 * target->points[3 * i]; /* tilted by 0.01 mm: crosses the plane */
    fin_render_options o;
    fin_render_options_default(&o);
    o.field = "x";
    o.width = 200;
    o.height = 200;
    o.view = FIN_VIEW_ATRIAL;
    o.colorbar = 0;
    TEST_OK(fin_render_figure(renderer, mesh, &o, &bare, NULL));
    o.target = target;
    TEST_OK(fin_render_figure(renderer, mesh, &o, &on, NULL));
    for (size_t i = 0; i < target->n_points; i++)
        target->points[3 * i + 2] = 0.2;
    TEST_OK(fin_render_figure(renderer, mesh, &o, &lifted, NULL));
    size_t n = 3 * (size_t)bare->width * (size_t)bare->height, differ_on = 0, differ_lifted = 0;
    for (size_t i = 0; i < n; i++) {
        differ_on += bare->rgb[i] != on->rgb[i];
        differ_lifted += abs((int)bare->rgb[i] - (int)lifted->rgb[i]) > 8;
    }
    TEST_CHECK(differ_on == 0, "a target on the surface leaves it untouched (%zu channel values differ)", differ_on);
    TEST_CHECK(differ_lifted > n / 10, "a target 0.2 mm in front is blended over the surface (%zu of %zu values)",
               differ_lifted, n);
    fin_image_destroy(&bare);
    fin_image_destroy(&on);
    fin_image_destroy(&lifted);
    fin_mesh_destroy(&target);
    fin_mesh_destroy(&mesh);
}

/* Fail the n-th allocation for every n: a clean error and no leak each time. */
static void test_allocation_torture(void)
{
    pin_driver();
    TEST_CHECK(renderer, "renderer");
    fin_mesh *mesh = NULL, *target = NULL;
    TEST_OK(build_hemisphere(1.0, 4, 8, &mesh));
    TEST_OK(build_plane(2, &target));
    fin_render_options o;
    fin_render_options_default(&o);
    o.width = 160;
    o.height = 120;
    o.field = "height";
    o.view = FIN_VIEW_ALL;
    o.target = target;
    o.edges = 1;
    static const char *const cap[] = {"cap"};
    o.outlines = cap;
    o.n_outlines = 1;
    o.title = "t";
    fin_image *image = NULL;
    TEST_OK(fin_render_figure(renderer, mesh, &o, &image, NULL)); /* context and font exist now */
    fin_image_destroy(&image);
    struct figure_try attempt = {mesh, &o};
    TEST_ALLOC_TORTURE("fin_render_figure", 400, render_and_free, &attempt);
    fin_mesh_destroy(&target);
    fin_mesh_destroy(&mesh);
}

/* The stage: a mesh file in, a PNG out; clear errors and exit codes. */
static void test_stage(void)
{
    char stage[1024], input[512], output[512], out[4096];
    snprintf(stage, sizeof stage, "%s/finesse-render", test_bin_dir());
    if (access(stage, X_OK) != 0) {
        test_skip("%s not built", stage);
        return;
    }
    fin_mesh *mesh = NULL;
    TEST_OK(build_hemisphere(10.0, 12, 32, &mesh));
    fin_array *u;
    TEST_OK(fin_mesh_add_point_array(mesh, "displacement", FIN_ARRAY_REAL, 3, &u));
    for (size_t p = 0; p < mesh->n_points; p++)
        u->reals[3 * p + 2] = 0.1 * mesh->points[3 * p];
    snprintf(input, sizeof input, "%s/hemisphere.vtk", test_tmp_dir());
    snprintf(output, sizeof output, "%s/figure.png", test_tmp_dir());
    TEST_OK(fin_mesh_write(mesh, input, FIN_SPACE_LPS));
    fin_mesh_destroy(&mesh);
    int rc = test_run(out, sizeof out, "GALLIUM_DRIVER=llvmpipe %s %s -o %s --field height --view all "
                      "--size 400x300 --title 'A title' --edges --outline cap -q",
                      stage, input, output);
    TEST_CHECK(rc == 0, "stage failed (%d): %s", rc, out);
    fin_image *image = NULL;
    TEST_OK(fin_png_read(output, &image));
    TEST_CHECK(image->width == 400 && image->height == 300, "size %dx%d", image->width, image->height);
    fin_image_destroy(&image);
    /* several fields and views in one call: one figure each, OUT-<field>-<view>.png, each
     * byte for byte the figure a call of its own makes (same context reused: no state leaks
     * from one figure into the next) */
    const char *dir = test_tmp_dir();
    rc = test_run(out, sizeof out, "%s %s -o %s/multi.png --field height,cap --view atrial,side "
                  "--size 200x150 -q", stage, input, dir);
    TEST_CHECK(rc == 0, "several figures (%d): %s", rc, out);
    static const char *const combos[] = {"height-atrial", "height-side", "cap-atrial", "cap-side"};
    for (int i = 0; i < 4; i++) {
        char name[1024];
        snprintf(name, sizeof name, "%s/multi-%s.png", dir, combos[i]);
        TEST_CHECK(test_file_exists(name), "%s missing", name);
    }
    snprintf(output, sizeof output, "%s/multi.png", dir);
    TEST_CHECK(!test_file_exists(output), "no multi.png when there are several figures");
    rc = test_run(out, sizeof out, "%s %s -o %s/single.png --field cap --view side --size 200x150 -q",
                  stage, input, dir);
    TEST_CHECK(rc == 0, "single figure (%d): %s", rc, out);
    {
        char a[1024], b[1024], *da = NULL, *db = NULL;
        size_t na = 0, nb = 0;
        snprintf(a, sizeof a, "%s/multi-cap-side.png", dir);
        snprintf(b, sizeof b, "%s/single.png", dir);
        TEST_OK(fin_file_read_all(a, &da, &na));
        TEST_OK(fin_file_read_all(b, &db, &nb));
        int same = na == nb && memcmp(da, db, na) == 0;
        fin_free(da);
        fin_free(db);
        TEST_CHECK(same, "4th figure of one call and the same figure alone differ (%zu, %zu bytes)", na, nb);
    }
    rc = test_run(out, sizeof out, "%s %s -o %s/fields.png --field height,cap -q", stage, input, dir);
    snprintf(output, sizeof output, "%s/fields-cap.png", dir);
    TEST_CHECK(rc == 0 && test_file_exists(output), "several fields, one view: OUT-<field>.png (%d): %s", rc,
               out);
    /* one bad field: refused before anything is drawn or written */
    TEST_RUN_EXPECT(out, sizeof out, 2, "'nope'", "%s %s -o %s/fail.png --field height,nope -q", stage, input,
                    dir);
    TEST_RUN_EXPECT(out, sizeof out, 2, "listed twice", "%s %s -o %s/fail.png --view side,side", stage, input,
                    dir);
    test_run(out, sizeof out, "ls %s", dir);
    TEST_CHECK(!strstr(out, "fail") && !strstr(out, ".tmp-"), "a refused call left files: %s", out);
    snprintf(output, sizeof output, "%s/figure.png", test_tmp_dir());

    TEST_RUN_EXPECT(out, sizeof out, 2, "'nope'", "%s %s -o %s --field nope -q", stage, input, output);
    TEST_RUN_EXPECT(out, sizeof out, 2, "size", "%s %s -o %s --size 0x100", stage, input, output);
    TEST_RUN_EXPECT(out, sizeof out, 2, "range", "%s %s -o %s --range 2:1", stage, input, output);
    TEST_RUN_EXPECT(out, sizeof out, 1, "none.vtk", "%s %s/none.vtk -o %s", stage, test_tmp_dir(), output);
    TEST_RUN_EXPECT(out, sizeof out, 1, "/nonexistent-folder", "%s %s -o /nonexistent-folder/f.png", stage, input);
    /* a mesh file with points and no cells */
    fin_mesh *empty = NULL;
    const double xyz[] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    TEST_OK(fin_mesh_create(&empty));
    TEST_OK(fin_mesh_set_points(empty, 3, xyz));
    snprintf(input, sizeof input, "%s/empty.vtk", test_tmp_dir());
    int written = fin_mesh_write(empty, input, FIN_SPACE_LPS);
    fin_mesh_destroy(&empty);
    if (written == FIN_OK) {
        TEST_RUN_EXPECT(out, sizeof out, 1, "nothing to draw", "%s %s -o %s", stage, input, output);
    }
    TEST_RUN_EXPECT(out, sizeof out, 2, "-o", "%s %s", stage, input);
    TEST_RUN_EXPECT(out, sizeof out, 0, "--view", "%s --help", stage);
}

/* A real valve mesh (Texas TriValve 1.1, when ../shared/data is there): the atrial
 * direction found from the mesh agrees with the data set's own statement that
 * its annulus curve runs clockwise seen from the atrium, and the side view
 * shows the leaflets. */
static void test_texas_trivalve(void)
{
    char path[1024], curve[1024]; /* test_shared_data returns one static buffer */
    const char *found = test_shared_data("texas-trivalve-1.1/healthy/reference.vtk");
    if (!found || !test_shared_data("texas-trivalve-1.1/healthy/annulus_diastole.mrk.json")) {
        test_skip("texas-trivalve-1.1 not in ../shared/data");
        return;
    }
    snprintf(path, sizeof path, "%s", test_shared_data("texas-trivalve-1.1/healthy/reference.vtk"));
    snprintf(curve, sizeof curve, "%s",
             test_shared_data("texas-trivalve-1.1/healthy/annulus_diastole.mrk.json"));
    pin_driver();
    TEST_CHECK(renderer, "renderer");
    fin_mesh *mesh = NULL;
    fin_markup *markup = NULL;
    fin_image *image = NULL;
    fin_render_info info;
    TEST_OK(fin_mesh_read(path, &mesh));
    TEST_OK(fin_markup_read(curve, 0, &markup));
    fin_render_options o;
    fin_render_options_default(&o);
    o.width = 400;
    o.height = 300;
    o.view = FIN_VIEW_SIDE;
    o.field = "leaflet";
    int status = fin_render_figure(renderer, mesh, &o, &image, &info);
    double area[3] = {0, 0, 0};
    for (size_t i = 0; i < markup->n_points; i++) {
        const double *a = markup->points + 3 * i, *b = markup->points + 3 * ((i + 1) % markup->n_points);
        area[0] += 0.5 * (a[1] * b[2] - a[2] * b[1]);
        area[1] += 0.5 * (a[2] * b[0] - a[0] * b[2]);
        area[2] += 0.5 * (a[0] * b[1] - a[1] * b[0]);
    }
    fin_markup_destroy(&markup);
    fin_mesh_destroy(&mesh);
    TEST_OK(status);
    double along = area[0] * info.annulus_normal[0] + area[1] * info.annulus_normal[1] +
                   area[2] * info.annulus_normal[2];
    double norm = sqrt(area[0] * area[0] + area[1] * area[1] + area[2] * area[2]);
    /* clockwise seen from the atrium: the curve's area vector points away from the viewer */
    TEST_CHECK(along < -0.9 * norm, "annulus normal %.3f %.3f %.3f vs curve area vector (cos %.3f)",
               info.annulus_normal[0], info.annulus_normal[1], info.annulus_normal[2], along / norm);
    size_t covered = 0;
    for (int i = 0; i < image->width * image->height; i++)
        covered += image->rgb[3 * i] != 255 || image->rgb[3 * i + 1] != 255;
    TEST_CHECK(covered > (size_t)(0.2 * image->width * image->height), "only %zu pixels drawn", covered);
    fin_image_destroy(&image);
}

TEST_MAIN(TEST(test_colormap_tables), TEST(test_ticks), TEST(test_hemisphere_colours),
          TEST(test_colorbar_and_cell_field), TEST(test_nonfinite_values), TEST(test_baselines),
          TEST(test_baseline_failure_writes_diff), TEST(test_deterministic),
          TEST(test_deformed), TEST(test_deformed_keeps_atrium), TEST(test_bad_inputs), TEST(test_overlay_on_surface), TEST(test_allocation_torture), TEST(test_stage),
          TEST(test_texas_trivalve))
