/* test_plot.c: render/plot.h basics: image size, axes drawn, data points at the
 * pixel the axis mapping predicts (computed here from the plot area and the range),
 * the IQR band drawn between its bounds, the Pareto front of a hand-made set, a
 * log axis, bad arguments rejected, named ticks (the axis range they imply), point
 * labels drawn only where given, and a legend that moves off the data.
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "log.h"
#include "plot.h"
#include "test.h"

static const unsigned char *pixel(const fin_image *img, int x, int y)
{
    return img->rgb + 3 * ((size_t)y * (size_t)img->width + (size_t)x);
}

/* Distance in RGB from a colour. */
static int colour_distance(const unsigned char *p, int r, int g, int b)
{
    return abs(p[0] - r) + abs(p[1] - g) + abs(p[2] - b);
}

static void test_plot_scatter_pixels(void)
{
    fin_plot *plot = NULL;
    fin_image *img = NULL;
    TEST_OK(fin_plot_create(640, 480, &plot));
    TEST_OK(fin_plot_set_title(plot, "title"));
    TEST_OK(fin_plot_set_axis(plot, FIN_PLOT_X, "x label", 0));
    TEST_OK(fin_plot_set_axis(plot, FIN_PLOT_Y, "y label", 0));
    TEST_OK(fin_plot_set_range(plot, FIN_PLOT_X, 0.0, 10.0));
    TEST_OK(fin_plot_set_range(plot, FIN_PLOT_Y, -1.0, 1.0));
    const double x[1] = {7.5}, y[1] = {0.5};
    TEST_OK(fin_plot_add_scatter(plot, NULL, 1, x, y, 0));
    TEST_OK(fin_plot_render(plot, &img));
    TEST_CHECK(img->width == 640 && img->height == 480, "image %d x %d", img->width, img->height);
    int l, t, r, b;
    TEST_OK(fin_plot_area(plot, &l, &t, &r, &b));
    TEST_CHECK(l > 0 && t > 0 && r < 639 && b < 479 && r - l > 300 && b - t > 200, "area %d %d %d %d", l, t, r, b);
    /* Axes box: black pixels along the left and bottom edges of the area. */
    for (int k = 0; k < 5; ++k) {
        int yy = t + (b - t) * k / 4, xx = l + (r - l) * k / 4;
        TEST_CHECK(colour_distance(pixel(img, l, yy), 0, 0, 0) < 30, "left axis at row %d", yy);
        TEST_CHECK(colour_distance(pixel(img, xx, b), 0, 0, 0) < 30, "bottom axis at column %d", xx);
    }
    /* The point: linear map of the fixed range onto the area, computed here. */
    double px_expect = l + (7.5 - 0.0) / 10.0 * (r - l), py_expect = b - (0.5 + 1.0) / 2.0 * (b - t);
    double px, py;
    TEST_OK(fin_plot_map(plot, 7.5, 0.5, &px, &py));
    TEST_CHECK(fabs(px - px_expect) < 1e-9 && fabs(py - py_expect) < 1e-9, "map (%g, %g) vs (%g, %g)", px,
               py, px_expect, py_expect);
    /* The marker (first palette colour, 0 114 178) covers the pixel at the point, within 1 px
     * (pixel centres are at +0.5). */
    int found = 0;
    for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx)
            found |= colour_distance(pixel(img, (int)px_expect + dx, (int)py_expect + dy), 0, 114, 178) < 40;
    TEST_CHECK(found, "no marker colour at the point's pixel (%g, %g)", px_expect, py_expect);
    /* ... and not far away from it (white background in the empty top-left of the area). */
    TEST_CHECK(colour_distance(pixel(img, l + 20, t + 20), 255, 255, 255) < 30, "background not white");
    fin_image_destroy(&img);
    fin_plot_destroy(&plot);
}

static void test_plot_band_and_log(void)
{
    fin_plot *plot = NULL;
    fin_image *img = NULL;
    TEST_OK(fin_plot_create(800, 600, &plot));
    TEST_OK(fin_plot_set_axis(plot, FIN_PLOT_X, "time (s)", 1));
    TEST_OK(fin_plot_set_range(plot, FIN_PLOT_X, 1.0, 1000.0));
    TEST_OK(fin_plot_set_range(plot, FIN_PLOT_Y, 0.0, 4.0));
    const double x[3] = {1.0, 10.0, 100.0}, y[3] = {2, 2, 2}, lo[3] = {1, 1, 1}, hi[3] = {3, 3, 3};
    TEST_OK(fin_plot_add_line(plot, "median", 3, x, y, lo, hi));
    TEST_OK(fin_plot_render(plot, &img));
    int l, t, r, b;
    TEST_OK(fin_plot_area(plot, &l, &t, &r, &b));
    /* Log axis: x = 10 lies a third of the way (one of three decades). */
    double px, py;
    TEST_OK(fin_plot_map(plot, 10.0, 2.0, &px, &py));
    TEST_CHECK(fabs(px - (l + (r - l) / 3.0)) < 1e-9, "log map %g vs %g", px, l + (r - l) / 3.0);
    /* Band: tinted (not white, not the line colour) at y = 2.6 between x = 3 and 30; white at y = 3.4. */
    double bx, by, wy;
    TEST_OK(fin_plot_map(plot, 30.0, 2.6, &bx, &by));
    TEST_OK(fin_plot_map(plot, 30.0, 3.4, &bx, &wy));
    const unsigned char *in = pixel(img, (int)bx, (int)by), *out = pixel(img, (int)bx, (int)wy);
    TEST_CHECK(colour_distance(in, 255, 255, 255) > 40 && colour_distance(in, 0, 114, 178) > 60,
               "band pixel %d %d %d", in[0], in[1], in[2]);
    TEST_CHECK(colour_distance(out, 255, 255, 255) < 30, "outside the band %d %d %d", out[0], out[1], out[2]);
    fin_log_capture(1);
    int st = fin_plot_map(plot, -1.0, 2.0, &px, &py);
    fin_log_capture(0);
    TEST_CHECK(st != FIN_OK, "negative x on a log axis accepted");
    fin_clear_error();
    fin_image_destroy(&img);
    fin_plot_destroy(&plot);
}

static void test_plot_pareto(void)
{
    /* Minimize both: (1,5) (2,3) (4,1) are the front; (3,4) is dominated by (2,3); (4,2) by
     * (4,1); (5,5) by all; NaN never on it; a duplicate of a front point is on it. */
    const double x[8] = {1, 2, 3, 4, 4, 5, NAN, 2}, y[8] = {5, 3, 4, 1, 2, 5, 0, 3};
    const unsigned char want[8] = {1, 1, 0, 1, 0, 0, 0, 1};
    unsigned char on[8];
    size_t n = fin_plot_pareto(8, x, y, on);
    TEST_CHECK(n == 4, "front size %zu", n);
    for (int i = 0; i < 8; ++i)
        TEST_CHECK(on[i] == want[i], "point %d: on front %d, expected %d", i, on[i], want[i]);
    fin_plot *plot = NULL;
    fin_image *img = NULL;
    TEST_OK(fin_plot_create(400, 300, &plot));
    TEST_OK(fin_plot_add_scatter(plot, "runs", 8, x, y, 1));
    TEST_OK(fin_plot_render(plot, &img));
    fin_image_destroy(&img);
    fin_plot_destroy(&plot);
}

static void test_plot_bad_arguments(void)
{
    fin_plot *plot = NULL;
    fin_log_capture(1);
    TEST_CHECK(fin_plot_create(10, 10, &plot) == FIN_ERR_USAGE && !plot, "tiny plot accepted");
    TEST_OK(fin_plot_create(300, 200, &plot));
    TEST_CHECK(fin_plot_set_range(plot, FIN_PLOT_Y, 1.0, 1.0) == FIN_ERR_USAGE, "empty range accepted");
    double px, py;
    TEST_CHECK(fin_plot_map(plot, 0, 0, &px, &py) == FIN_ERR_USAGE, "map before render accepted");
    const double x[1] = {1}, y[1] = {1};
    TEST_CHECK(fin_plot_add_line(plot, "x", 1, x, y, x, NULL) == FIN_ERR_USAGE, "half a band accepted");
    fin_log_capture(0);
    fin_clear_error();
    fin_plot_destroy(&plot);
    fin_plot_destroy(&plot);
}

static void test_plot_named_ticks_and_labels(void)
{
    /* Named ticks 0, 1, 2 on a free x axis with data over [0, 2]: the axis gets a third
     * of the tick spacing on either side, so the range is [-1/3, 7/3] and x = 0 lies at
     * 1/8 of the area's width (closed form of the linear map). */
    fin_plot *plot = NULL;
    fin_image *img = NULL;
    TEST_OK(fin_plot_create(800, 600, &plot));
    const double tv[3] = {0, 1, 2};
    const char *tl[3] = {"none", "commissures", "commissures + coaptation"};
    TEST_OK(fin_plot_set_ticks(plot, FIN_PLOT_X, 3, tv, tl));
    TEST_OK(fin_plot_set_range(plot, FIN_PLOT_Y, 0.0, 1.0));
    const double x[3] = {0, 1, 2}, y[3] = {0.5, 0.5, 0.5};
    const char *labels[3] = {"a", NULL, "c"};
    TEST_OK(fin_plot_add_scatter_labeled(plot, "runs", 3, x, y, labels, 0));
    TEST_OK(fin_plot_render(plot, &img));
    int l, t, r, b;
    TEST_OK(fin_plot_area(plot, &l, &t, &r, &b));
    double px, py;
    TEST_OK(fin_plot_map(plot, 0.0, 0.5, &px, &py));
    TEST_CHECK(fabs(px - (l + (r - l) / 8.0)) < 1e-9, "x = 0 at %g, expected %g", px, l + (r - l) / 8.0);
    /* A point label: grey text pixels (90 90 90 antialiased: dark, not blue) up to 40 px
     * right of and above the labelled point; none beside the unlabelled one. */
    int labelled = 0, unlabelled = 0;
    double qx, qy;
    TEST_OK(fin_plot_map(plot, 1.0, 0.5, &qx, &qy));
    for (int dy = -30; dy <= -2; ++dy)
        for (int dx = 6; dx <= 40; ++dx) {
            const unsigned char *a = pixel(img, (int)px + dx, (int)py + dy);
            const unsigned char *c = pixel(img, (int)qx + dx, (int)qy + dy);
            labelled += abs(a[0] - a[2]) < 30 && a[0] < 200;
            unlabelled += abs(c[0] - c[2]) < 30 && c[0] < 200;
        }
    TEST_CHECK(labelled > 5 && unlabelled == 0, "label pixels %d beside 'a', %d beside the unlabelled point",
               labelled, unlabelled);
    fin_image_destroy(&img);
    fin_log_capture(1);
    const char *bad[1] = {NULL};
    TEST_CHECK(fin_plot_set_ticks(plot, FIN_PLOT_X, 1, tv, bad) == FIN_ERR_USAGE, "tick without a label accepted");
    const double inf[1] = {INFINITY};
    TEST_CHECK(fin_plot_set_ticks(plot, FIN_PLOT_X, 1, inf, tl) == FIN_ERR_USAGE, "infinite tick accepted");
    fin_log_capture(0);
    fin_clear_error();
    fin_plot_destroy(&plot);
}

static void test_plot_legend_avoids_data(void)
{
    /* Points crowd the top-right corner (where the legend used to sit): the legend goes to
     * another corner, so the marker colour stays visible at each of those points. */
    fin_plot *plot = NULL;
    fin_image *img = NULL;
    TEST_OK(fin_plot_create(800, 600, &plot));
    TEST_OK(fin_plot_set_range(plot, FIN_PLOT_X, 0.0, 10.0));
    TEST_OK(fin_plot_set_range(plot, FIN_PLOT_Y, 0.0, 10.0));
    const double x[4] = {9.0, 9.5, 8.5, 1.0}, y[4] = {9.5, 9.0, 9.0, 1.0};
    TEST_OK(fin_plot_add_scatter(plot, "a series with a long legend text", 4, x, y, 0));
    TEST_OK(fin_plot_render(plot, &img));
    for (int i = 0; i < 3; ++i) {
        double px, py;
        TEST_OK(fin_plot_map(plot, x[i], y[i], &px, &py));
        const unsigned char *c = pixel(img, (int)px, (int)py);
        TEST_CHECK(colour_distance(c, 0, 114, 178) < 40, "point %d hidden: %d %d %d", i, c[0], c[1], c[2]);
    }
    fin_image_destroy(&img);
    fin_plot_destroy(&plot);
}

TEST_MAIN(TEST(test_plot_scatter_pixels), TEST(test_plot_band_and_log), TEST(test_plot_pareto),
          TEST(test_plot_bad_arguments), TEST(test_plot_named_ticks_and_labels),
          TEST(test_plot_legend_avoids_data))
