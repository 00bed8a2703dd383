/* plot.h: 2D plots into RGB images (no plotting library): line plots with an
 * interquartile band, scatter plots with a marked Pareto front, linear or
 * logarithmic axes with "nice" ticks (1-2-5 steps; decades on log axes), axis
 * labels, a title (set smaller when it would not fit) and a legend (in the corner
 * of the plot area that hides the fewest points), optional labels per point and
 * fixed tick texts; lines, markers and text antialiased (text via text.h).  Used by finesse-report for the study and error-vs-run-time figures.
 *
 * Use: fin_plot_create, then fin_plot_set_* and fin_plot_add_* (the data are
 * copied), then fin_plot_render (or fin_plot_write_png); fin_plot_map gives the
 * pixel of a data point in the rendered image (tests use it).  Values that are
 * not finite (or not positive on a log axis) are left out of a series.
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#ifndef FIN_PLOT_H
#define FIN_PLOT_H

#include <stddef.h>

#include "image.h"

typedef struct fin_plot fin_plot;

enum fin_plot_axis_id { FIN_PLOT_X = 0, FIN_PLOT_Y = 1 };

/** A plot of @p width x @p height pixels (at least 200 x 150). */
int fin_plot_create(int width, int height, fin_plot **out);
/** Free a plot; accepts NULL and *plot == NULL; sets *plot = NULL. */
void fin_plot_destroy(fin_plot **plot);
/** Title drawn above the plot area (copied; NULL or "": none). */
int fin_plot_set_title(fin_plot *plot, const char *title);
/** Axis label (copied) and scale: @p log_scale 1 for a logarithmic axis. */
int fin_plot_set_axis(fin_plot *plot, enum fin_plot_axis_id axis, const char *label, int log_scale);
/** Fixed axis range (min < max; positive on a log axis); default: the data's, padded. */
int fin_plot_set_range(fin_plot *plot, enum fin_plot_axis_id axis, double min, double max);
/**
 * Line through (x[i], y[i]) sorted by x, with markers; @p lo / @p hi (both or
 * neither may be NULL) give a band drawn semi-transparently behind the line
 * (e.g. the interquartile range).  @p label (copied) goes into the legend.
 */
int fin_plot_add_line(fin_plot *plot, const char *label, size_t n, const double *x,
                      const double *y, const double *lo, const double *hi);
/**
 * Scatter of the points (x[i], y[i]); with @p mark_pareto the points of the
 * Pareto front (smallest x and y: fin_plot_pareto) are ringed and joined by a
 * staircase line, with a second legend entry "<label>: Pareto front".
 */
int fin_plot_add_scatter(fin_plot *plot, const char *label, size_t n, const double *x,
                         const double *y, int mark_pareto);
/**
 * The same, with a text per point (@p point_labels: n texts, an entry may be NULL;
 * copied) drawn small next to it, e.g. which variant of a study a run was.
 */
int fin_plot_add_scatter_labeled(fin_plot *plot, const char *label, size_t n, const double *x,
                                 const double *y, const char *const *point_labels, int mark_pareto);
/**
 * Ticks of @p axis at the @p n values with their texts (copied; at most 64), e.g.
 * the categories of a discrete study; n = 0 goes back to the automatic ticks.
 */
int fin_plot_set_ticks(fin_plot *plot, enum fin_plot_axis_id axis, size_t n, const double *values,
                       const char *const *labels);
/** Draw the plot into a new image (caller destroys it). */
int fin_plot_render(fin_plot *plot, fin_image **out);
/** Render and write an RGB PNG atomically. */
int fin_plot_write_png(fin_plot *plot, const char *path);
/**
 * Pixel (column @p px, row @p py, row 0 at the top) of data point (x, y) in
 * the last rendered image; FIN_ERR_USAGE before the first render or for a
 * point that cannot be drawn (log axis, non-finite).
 */
int fin_plot_map(const fin_plot *plot, double x, double y, double *px, double *py);
/** The plot area of the last render: left, top, right, bottom pixel. */
int fin_plot_area(const fin_plot *plot, int *left, int *top, int *right, int *bottom);

/**
 * Pareto front for minimizing both x and y: on_front[i] = 1 when no other point
 * is at most as large in both coordinates and smaller in one (duplicates of a
 * front point are all on it).  Non-finite points are never on the front.
 * Returns the number of front points.  O(n^2), for report-sized n.
 */
size_t fin_plot_pareto(size_t n, const double *x, const double *y, unsigned char *on_front);

#endif /* FIN_PLOT_H */
