/* plot.c: 2D line and scatter plots into RGB images (see plot.h).
 *
 * Antialiasing by coverage: a pixel centre at distance d from the ideal shape
 * (segment of width w, disc of radius r, ring) is covered by clamp(w/2 + 1/2 - d)
 * (resp. clamp(r + 1/2 - d)), the area of a unit pixel under a straight edge
 * crossing it at right angles; blended with that alpha.  Ticks: a step of
 * 1, 2 or 5 x 10^k closest above range/6 (linear axes); decades, with 2 and 5
 * between them when the axis spans under three decades (log axes).  Pareto
 * front: plain O(n^2) dominance test.
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#include "plot.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "log.h"
#include "png_out.h"
#include "text.h"

enum { SERIES_LINE = 0, SERIES_SCATTER = 1 };

typedef struct plot_series {
    int type;
    char *label;
    size_t n;
    double *x, *y, *lo, *hi; /* lo, hi may be NULL */
    char **point_labels;     /* n texts or NULL (scatter only) */
    int pareto;
} plot_series;

typedef struct plot_axis {
    char *label;
    int log_scale;
    int fixed;
    double min, max; /* fixed range, or computed at render */
    int n_ticks;     /* > 0: these ticks and labels instead of the automatic ones */
    double *tick_values;
    char **tick_labels;
} plot_axis;

struct fin_plot {
    int width, height;
    char *title;
    plot_axis axis[2];
    plot_series *series;
    size_t n_series;
    /* last render: plot area and the data range drawn */
    int rendered;
    int left, top, right, bottom;
    double lo[2], hi[2];
};

/* Okabe-Ito colours (distinguishable with colour-vision deficiencies). */
static const unsigned char PALETTE[][3] = {
    {0, 114, 178}, {213, 94, 0}, {0, 158, 115}, {204, 121, 167}, {86, 180, 233}, {230, 159, 0},
};
static const unsigned char BLACK[3] = {0, 0, 0};
static const unsigned char GRID[3] = {225, 225, 225};
static const unsigned char WHITE[3] = {255, 255, 255};
static const unsigned char GREY[3] = {90, 90, 90};

int fin_plot_create(int width, int height, fin_plot **out)
{
    *out = NULL;
    if (width < 200 || height < 150 || width > 16384 || height > 16384)
        return fin_error(FIN_ERR_USAGE, "plot size %d x %d outside 200x150 .. 16384x16384", width,
                         height);
    fin_plot *p = fin_calloc(1, sizeof *p);
    if (!p)
        return fin_error(FIN_ERR_MEMORY, "out of memory for a plot");
    p->width = width;
    p->height = height;
    *out = p;
    return FIN_OK;
}

static void free_texts(char **texts, size_t n)
{
    if (!texts)
        return;
    for (size_t i = 0; i < n; ++i)
        fin_free(texts[i]);
    fin_free(texts);
}

/* A copy of n texts (NULL entries stay NULL); NULL with *status set when out of memory. */
static char **copy_texts(const char *const *texts, size_t n, int *status)
{
    if (!texts || *status != FIN_OK)
        return NULL;
    char **c = fin_calloc(n ? n : 1, sizeof *c);
    for (size_t i = 0; c && i < n; ++i)
        if (texts[i] && !(c[i] = fin_strdup(texts[i]))) {
            free_texts(c, n);
            c = NULL;
        }
    if (!c)
        *status = fin_error(FIN_ERR_MEMORY, "out of memory for plot labels");
    return c;
}

static void series_free(plot_series *s)
{
    free_texts(s->point_labels, s->n);
    fin_free(s->label);
    fin_free(s->x);
    fin_free(s->y);
    fin_free(s->lo);
    fin_free(s->hi);
}

void fin_plot_destroy(fin_plot **plot)
{
    if (!plot || !*plot)
        return;
    fin_plot *p = *plot;
    for (size_t i = 0; i < p->n_series; ++i)
        series_free(&p->series[i]);
    fin_free(p->series);
    fin_free(p->title);
    for (int a = 0; a < 2; ++a) {
        fin_free(p->axis[a].label);
        fin_free(p->axis[a].tick_values);
        free_texts(p->axis[a].tick_labels, (size_t)p->axis[a].n_ticks);
    }
    fin_free(p);
    *plot = NULL;
}

static int replace_text(char **slot, const char *text)
{
    char *copy = NULL;
    if (text && text[0]) {
        copy = fin_strdup(text);
        if (!copy)
            return fin_error(FIN_ERR_MEMORY, "out of memory for plot text");
    }
    fin_free(*slot);
    *slot = copy;
    return FIN_OK;
}

int fin_plot_set_title(fin_plot *plot, const char *title)
{
    return replace_text(&plot->title, title);
}

int fin_plot_set_axis(fin_plot *plot, enum fin_plot_axis_id axis, const char *label, int log_scale)
{
    if (axis != FIN_PLOT_X && axis != FIN_PLOT_Y)
        return fin_error(FIN_ERR_USAGE, "plot axis %d is neither x nor y", (int)axis);
    plot->axis[axis].log_scale = log_scale != 0;
    return replace_text(&plot->axis[axis].label, label);
}

int fin_plot_set_range(fin_plot *plot, enum fin_plot_axis_id axis, double min, double max)
{
    if (axis != FIN_PLOT_X && axis != FIN_PLOT_Y)
        return fin_error(FIN_ERR_USAGE, "plot axis %d is neither x nor y", (int)axis);
    if (!(isfinite(min) && isfinite(max) && min < max))
        return fin_error(FIN_ERR_USAGE, "plot range [%g, %g]: needs finite min < max", min, max);
    plot->axis[axis].fixed = 1;
    plot->axis[axis].min = min;
    plot->axis[axis].max = max;
    return FIN_OK;
}

int fin_plot_set_ticks(fin_plot *plot, enum fin_plot_axis_id axis, size_t n, const double *values,
                       const char *const *labels)
{
    if (axis != FIN_PLOT_X && axis != FIN_PLOT_Y)
        return fin_error(FIN_ERR_USAGE, "plot axis %d is neither x nor y", (int)axis);
    if (n > 64 || (n > 0 && (!values || !labels)))
        return fin_error(FIN_ERR_USAGE, "plot ticks: %zu values (at most 64, with their labels)", n);
    for (size_t i = 0; i < n; ++i)
        if (!isfinite(values[i]) || !labels[i])
            return fin_error(FIN_ERR_USAGE, "plot tick %zu: not a finite value with a label", i);
    plot_axis *a = &plot->axis[axis];
    int status = FIN_OK;
    double *v = n ? fin_malloc(n * sizeof *v) : NULL;
    char **t = copy_texts(labels, n, &status);
    if (n && (!v || !t)) {
        fin_free(v);
        free_texts(t, n);
        return status != FIN_OK ? status : fin_error(FIN_ERR_MEMORY, "out of memory for plot ticks");
    }
    if (n)
        memcpy(v, values, n * sizeof *v);
    fin_free(a->tick_values);
    free_texts(a->tick_labels, (size_t)a->n_ticks);
    a->tick_values = v;
    a->tick_labels = t;
    a->n_ticks = (int)n;
    return FIN_OK;
}

static double *copy_array(const double *a, size_t n, int *status)
{
    if (!a || *status != FIN_OK)
        return NULL;
    double *c = fin_malloc((n ? n : 1) * sizeof *c);
    if (!c) {
        *status = fin_error(FIN_ERR_MEMORY, "out of memory for plot data");
        return NULL;
    }
    memcpy(c, a, n * sizeof *c);
    return c;
}

static int add_series(fin_plot *p, int type, const char *label, size_t n, const double *x,
                      const double *y, const double *lo, const double *hi,
                      const char *const *point_labels, int pareto)
{
    if (!x || !y)
        return fin_error(FIN_ERR_USAGE, "plot series '%s' without x or y", label ? label : "");
    if ((lo == NULL) != (hi == NULL))
        return fin_error(FIN_ERR_USAGE, "plot series '%s': band needs both lo and hi",
                         label ? label : "");
    plot_series *grown = fin_realloc_array(p->series, p->n_series + 1, sizeof *grown);
    if (!grown)
        return fin_error(FIN_ERR_MEMORY, "out of memory for a plot series");
    p->series = grown;
    plot_series s = {type, NULL, n, NULL, NULL, NULL, NULL, NULL, pareto};
    int status = FIN_OK;
    if (label && label[0] && !(s.label = fin_strdup(label)))
        status = fin_error(FIN_ERR_MEMORY, "out of memory for a plot label");
    s.x = copy_array(x, n, &status);
    s.y = copy_array(y, n, &status);
    s.lo = copy_array(lo, n, &status);
    s.hi = copy_array(hi, n, &status);
    s.point_labels = copy_texts(point_labels, n, &status);
    if (status != FIN_OK) {
        series_free(&s);
        return status;
    }
    p->series[p->n_series++] = s;
    p->rendered = 0;
    return FIN_OK;
}

int fin_plot_add_line(fin_plot *plot, const char *label, size_t n, const double *x,
                      const double *y, const double *lo, const double *hi)
{
    return add_series(plot, SERIES_LINE, label, n, x, y, lo, hi, NULL, 0);
}

int fin_plot_add_scatter(fin_plot *plot, const char *label, size_t n, const double *x,
                         const double *y, int mark_pareto)
{
    return add_series(plot, SERIES_SCATTER, label, n, x, y, NULL, NULL, NULL, mark_pareto != 0);
}

int fin_plot_add_scatter_labeled(fin_plot *plot, const char *label, size_t n, const double *x,
                                 const double *y, const char *const *point_labels, int mark_pareto)
{
    return add_series(plot, SERIES_SCATTER, label, n, x, y, NULL, NULL, point_labels, mark_pareto != 0);
}

size_t fin_plot_pareto(size_t n, const double *x, const double *y, unsigned char *on_front)
{
    size_t count = 0;
    for (size_t i = 0; i < n; ++i) {
        on_front[i] = 0;
        if (!isfinite(x[i]) || !isfinite(y[i]))
            continue;
        int dominated = 0;
        for (size_t j = 0; j < n && !dominated; ++j) {
            if (j == i || !isfinite(x[j]) || !isfinite(y[j]))
                continue;
            if (x[j] <= x[i] && y[j] <= y[i] && (x[j] < x[i] || y[j] < y[i]))
                dominated = 1;
        }
        if (!dominated) {
            on_front[i] = 1;
            ++count;
        }
    }
    return count;
}

/* --- coordinates ------------------------------------------------------------ */

static int usable(const fin_plot *p, int axis, double v)
{
    return isfinite(v) && (!p->axis[axis].log_scale || v > 0.0);
}

static double to_unit(const fin_plot *p, int axis, double v)
{
    double lo = p->lo[axis], hi = p->hi[axis];
    if (p->axis[axis].log_scale)
        return (log10(v) - log10(lo)) / (log10(hi) - log10(lo));
    return (v - lo) / (hi - lo);
}

static double px_of(const fin_plot *p, double x)
{
    return p->left + to_unit(p, 0, x) * (p->right - p->left);
}

static double py_of(const fin_plot *p, double y)
{
    return p->bottom - to_unit(p, 1, y) * (p->bottom - p->top);
}

int fin_plot_map(const fin_plot *plot, double x, double y, double *px, double *py)
{
    if (!plot->rendered)
        return fin_error(FIN_ERR_USAGE, "fin_plot_map before fin_plot_render");
    if (!usable(plot, 0, x) || !usable(plot, 1, y))
        return fin_error(FIN_ERR_USAGE, "point (%g, %g) cannot be drawn on these axes", x, y);
    *px = px_of(plot, x);
    *py = py_of(plot, y);
    return FIN_OK;
}

int fin_plot_area(const fin_plot *plot, int *left, int *top, int *right, int *bottom)
{
    if (!plot->rendered)
        return fin_error(FIN_ERR_USAGE, "fin_plot_area before fin_plot_render");
    *left = plot->left;
    *top = plot->top;
    *right = plot->right;
    *bottom = plot->bottom;
    return FIN_OK;
}

/* Data range of one axis over every series (and band); padded. */
static void auto_range(fin_plot *p, int axis)
{
    if (p->axis[axis].fixed) {
        p->lo[axis] = p->axis[axis].min;
        p->hi[axis] = p->axis[axis].max;
        return;
    }
    double lo = INFINITY, hi = -INFINITY;
    for (size_t s = 0; s < p->n_series; ++s) {
        const plot_series *ser = &p->series[s];
        const double *arrays[3] = {axis ? ser->y : ser->x, axis ? ser->lo : NULL,
                                   axis ? ser->hi : NULL};
        for (int a = 0; a < 3; ++a) {
            if (!arrays[a])
                continue;
            for (size_t i = 0; i < ser->n; ++i) {
                double v = arrays[a][i];
                if (usable(p, axis, v)) {
                    lo = fmin(lo, v);
                    hi = fmax(hi, v);
                }
            }
        }
    }
    if (p->axis[axis].log_scale) {
        if (!(lo <= hi)) {
            lo = 1.0;
            hi = 10.0;
        }
        if (hi / lo < 1.01) {
            lo /= 2.0;
            hi *= 2.0;
        }
        double pad = pow(hi / lo, 0.05);
        lo /= pad;
        hi *= pad;
    } else {
        if (!(lo <= hi)) {
            lo = 0.0;
            hi = 1.0;
        }
        if (hi - lo <= 1e-12 * fmax(fabs(lo), fabs(hi))) {
            double d = lo != 0.0 ? 0.1 * fabs(lo) : 1.0;
            lo -= d;
            hi += d;
        }
        double pad = 0.05 * (hi - lo);
        /* Keep 0 as the lower end for non-negative data that start near it. */
        lo = (lo >= 0.0 && lo - pad < 0.0) ? 0.0 : lo - pad;
        hi += pad;
        /* Named ticks (categories): a third of their spacing free on either side. */
        const plot_axis *a = &p->axis[axis];
        if (a->n_ticks > 1) {
            double tmin = INFINITY, tmax = -INFINITY;
            for (int i = 0; i < a->n_ticks; ++i) {
                tmin = fmin(tmin, a->tick_values[i]);
                tmax = fmax(tmax, a->tick_values[i]);
            }
            double gap = (tmax - tmin) / (a->n_ticks - 1) / 3.0;
            lo = fmin(lo, tmin - gap);
            hi = fmax(hi, tmax + gap);
        }
    }
    p->lo[axis] = lo;
    p->hi[axis] = hi;
}

/* Tick values of an axis into t[] (at most max); returns the count. */
static int ticks(const fin_plot *p, int axis, double *t, int max, int *minor_log)
{
    double lo = p->lo[axis], hi = p->hi[axis];
    int n = 0;
    *minor_log = 0;
    if (p->axis[axis].n_ticks > 0) {
        for (int i = 0; i < p->axis[axis].n_ticks && n < max; ++i) {
            double v = p->axis[axis].tick_values[i];
            if (usable(p, axis, v) && v >= lo && v <= hi)
                t[n++] = v;
        }
        return n;
    }
    if (p->axis[axis].log_scale) {
        /* Decades; with 2 and 5 between them over at most three decades; with every
         * integer multiple over less than one; linear steps when even that gives
         * fewer than three ticks (a narrow positive range). */
        static const double mult[3][9] = {{1}, {1, 2, 5}, {1, 2, 3, 4, 5, 6, 7, 8, 9}};
        static const int n_mult[3] = {1, 3, 9};
        int k0 = (int)floor(log10(lo)), k1 = (int)ceil(log10(hi));
        int level = (k1 - k0) > 3 ? 0 : (hi / lo >= 10.0 ? 1 : 2);
        *minor_log = level > 0;
        for (int k = k0; k <= k1 && n < max; ++k)
            for (int m = 0; m < n_mult[level] && n < max; ++m) {
                double v = mult[level][m] * pow(10.0, k);
                if (v >= lo * (1 - 1e-9) && v <= hi * (1 + 1e-9))
                    t[n++] = v;
            }
        if (n >= 3)
            return n;
        n = 0;
    }
    double raw = (hi - lo) / 6.0, mag = pow(10.0, floor(log10(raw)));
    double step = mag;
    if (raw > 5 * mag)
        step = 10 * mag;
    else if (raw > 2 * mag)
        step = 5 * mag;
    else if (raw > mag)
        step = 2 * mag;
    for (double v = ceil(lo / step - 1e-9) * step; v <= hi + 1e-9 * step && n < max; v += step)
        if (usable(p, axis, v))
            t[n++] = fabs(v) < 1e-12 * step ? 0.0 : v;
    return n;
}

/* The label of tick value v: the axis's own label for it, else %g. */
static void axis_tick_label(const fin_plot *p, int axis, double v, char *buf, size_t size)
{
    for (int i = 0; i < p->axis[axis].n_ticks; ++i)
        if (p->axis[axis].tick_values[i] == v) {
            snprintf(buf, size, "%s", p->axis[axis].tick_labels[i]);
            return;
        }
    snprintf(buf, size, "%g", v);
}


/* --- drawing ---------------------------------------------------------------- */

typedef struct clip_rect {
    int x0, y0, x1, y1; /* inclusive */
} clip_rect;

static void blend(fin_image *img, const clip_rect *c, int x, int y, const unsigned char rgb[3],
                  double coverage)
{
    if (coverage <= 0.0 || x < c->x0 || y < c->y0 || x > c->x1 || y > c->y1)
        return;
    fin_image_blend(img, x, y, rgb, (int)lround(fmin(coverage, 1.0) * 255.0));
}

/* Antialiased segment of width w (pixels) from (ax, ay) to (bx, by). */
static void draw_segment(fin_image *img, const clip_rect *c, double ax, double ay, double bx,
                         double by, double w, const unsigned char rgb[3])
{
    double r = 0.5 * w + 1.0;
    int x0 = (int)floor(fmin(ax, bx) - r), x1 = (int)ceil(fmax(ax, bx) + r);
    int y0 = (int)floor(fmin(ay, by) - r), y1 = (int)ceil(fmax(ay, by) + r);
    x0 = x0 < c->x0 ? c->x0 : x0;
    y0 = y0 < c->y0 ? c->y0 : y0;
    x1 = x1 > c->x1 ? c->x1 : x1;
    y1 = y1 > c->y1 ? c->y1 : y1;
    double dx = bx - ax, dy = by - ay, len2 = dx * dx + dy * dy;
    for (int y = y0; y <= y1; ++y)
        for (int x = x0; x <= x1; ++x) {
            double qx = x + 0.5 - ax, qy = y + 0.5 - ay;
            double t = len2 > 0.0 ? (qx * dx + qy * dy) / len2 : 0.0;
            t = t < 0.0 ? 0.0 : (t > 1.0 ? 1.0 : t);
            double ex = qx - t * dx, ey = qy - t * dy, d = sqrt(ex * ex + ey * ey);
            blend(img, c, x, y, rgb, 0.5 * w + 0.5 - d);
        }
}

/* Antialiased disc (ring when ring_width > 0) of radius r at (cx, cy). */
static void draw_disc(fin_image *img, const clip_rect *c, double cx, double cy, double r,
                      double ring_width, const unsigned char rgb[3])
{
    double reach = r + ring_width + 1.0;
    for (int y = (int)floor(cy - reach); y <= (int)ceil(cy + reach); ++y)
        for (int x = (int)floor(cx - reach); x <= (int)ceil(cx + reach); ++x) {
            double d = hypot(x + 0.5 - cx, y + 0.5 - cy);
            double cov = ring_width > 0.0 ? 0.5 * ring_width + 0.5 - fabs(d - r) : r + 0.5 - d;
            blend(img, c, x, y, rgb, cov);
        }
}

/* Band between lo and hi (pixel rows) over the columns from xa to xb. */
static void draw_band(fin_image *img, const clip_rect *c, double xa, double loa, double hia,
                      double xb, double lob, double hib, const unsigned char rgb[3])
{
    for (int x = (int)floor(xa); x <= (int)ceil(xb); ++x) {
        double t = xb > xa ? (x + 0.5 - xa) / (xb - xa) : 0.0;
        if (t < 0.0 || t > 1.0)
            continue;
        double l = loa + t * (lob - loa), h = hia + t * (hib - hia);
        double top = fmin(l, h), bot = fmax(l, h);
        for (int y = (int)floor(top); y <= (int)ceil(bot); ++y) {
            double cov = fmin(y + 1.0, bot) - fmax((double)y, top); /* vertical coverage */
            blend(img, c, x, y, rgb, 0.28 * fmax(0.0, fmin(1.0, cov)));
        }
    }
}

static int text(fin_image *img, fin_font *font, int size, const char *s, int x, int y,
                const unsigned char rgb[3], int up)
{
    return fin_text_draw(img, font, size, s, x, y, rgb, up ? FIN_TEXT_UP : FIN_TEXT_HORIZONTAL);
}

/* Indices of the usable points of a series, sorted by x (lines). */
static size_t usable_points(const fin_plot *p, const plot_series *s, size_t *idx, int sort)
{
    size_t m = 0;
    for (size_t i = 0; i < s->n; ++i)
        if (usable(p, 0, s->x[i]) && usable(p, 1, s->y[i]))
            idx[m++] = i;
    if (sort)
        for (size_t i = 1; i < m; ++i) /* insertion sort: small n */
            for (size_t j = i; j > 0 && s->x[idx[j - 1]] > s->x[idx[j]]; --j) {
                size_t t = idx[j];
                idx[j] = idx[j - 1];
                idx[j - 1] = t;
            }
    return m;
}

static int draw_series(fin_plot *p, fin_image *img, const clip_rect *c, const plot_series *s,
                       const unsigned char rgb[3], double unit)
{
    size_t *idx = fin_malloc((s->n ? s->n : 1) * sizeof *idx);
    unsigned char *front = fin_malloc(s->n ? s->n : 1);
    int status = FIN_OK;
    if (!idx || !front) {
        status = fin_error(FIN_ERR_MEMORY, "out of memory drawing a plot series");
        goto cleanup;
    }
    size_t m = usable_points(p, s, idx, s->type == SERIES_LINE);
    if (s->type == SERIES_LINE) {
        if (s->lo)
            for (size_t k = 0; k + 1 < m; ++k) {
                size_t i = idx[k], j = idx[k + 1];
                if (!usable(p, 1, s->lo[i]) || !usable(p, 1, s->hi[i]) || !usable(p, 1, s->lo[j]) ||
                    !usable(p, 1, s->hi[j]))
                    continue;
                draw_band(img, c, px_of(p, s->x[i]), py_of(p, s->lo[i]), py_of(p, s->hi[i]),
                          px_of(p, s->x[j]), py_of(p, s->lo[j]), py_of(p, s->hi[j]), rgb);
            }
        for (size_t k = 0; k + 1 < m; ++k)
            draw_segment(img, c, px_of(p, s->x[idx[k]]), py_of(p, s->y[idx[k]]),
                         px_of(p, s->x[idx[k + 1]]), py_of(p, s->y[idx[k + 1]]), 2.0 * unit, rgb);
        for (size_t k = 0; k < m; ++k)
            draw_disc(img, c, px_of(p, s->x[idx[k]]), py_of(p, s->y[idx[k]]), 3.0 * unit, 0.0, rgb);
    } else {
        for (size_t k = 0; k < m; ++k)
            draw_disc(img, c, px_of(p, s->x[idx[k]]), py_of(p, s->y[idx[k]]), 3.5 * unit, 0.0, rgb);
        if (s->pareto) {
            /* Front of the usable points only (a log axis may hide some). */
            double *fx = fin_malloc((m ? m : 1) * sizeof *fx), *fy = fin_malloc((m ? m : 1) * sizeof *fy);
            if (!fx || !fy) {
                fin_free(fx);
                fin_free(fy);
                status = fin_error(FIN_ERR_MEMORY, "out of memory for a Pareto front");
                goto cleanup;
            }
            for (size_t k = 0; k < m; ++k) {
                fx[k] = s->x[idx[k]];
                fy[k] = s->y[idx[k]];
            }
            fin_plot_pareto(m, fx, fy, front);
            /* Front points in x order (idx is reused: the usable points are in fx, fy). */
            size_t nf = 0;
            for (size_t k = 0; k < m; ++k)
                if (front[k])
                    idx[nf++] = k;
            for (size_t i = 1; i < nf; ++i)
                for (size_t j = i; j > 0 && (fx[idx[j - 1]] > fx[idx[j]] ||
                                             (fx[idx[j - 1]] == fx[idx[j]] && fy[idx[j - 1]] > fy[idx[j]]));
                     --j) {
                    size_t t = idx[j];
                    idx[j] = idx[j - 1];
                    idx[j - 1] = t;
                }
            /* Staircase: along x at the previous y, then down to the next point. */
            for (size_t i = 0; i < nf; ++i) {
                double bx = px_of(p, fx[idx[i]]), by = py_of(p, fy[idx[i]]);
                if (i > 0) {
                    double ax = px_of(p, fx[idx[i - 1]]), ay = py_of(p, fy[idx[i - 1]]);
                    draw_segment(img, c, ax, ay, bx, ay, 1.2 * unit, GREY);
                    draw_segment(img, c, bx, ay, bx, by, 1.2 * unit, GREY);
                }
            }
            for (size_t i = 0; i < nf; ++i)
                draw_disc(img, c, px_of(p, fx[idx[i]]), py_of(p, fy[idx[i]]), 6.5 * unit, 1.6 * unit,
                          BLACK);
            fin_free(fx);
            fin_free(fy);
        }
    }
cleanup:
    fin_free(idx);
    fin_free(front);
    return status;
}

int fin_plot_render(fin_plot *plot, fin_image **out)
{
    fin_plot *p = plot;
    fin_image *img = NULL;
    fin_font *font = NULL;
    int status = FIN_OK;
    *out = NULL;
    FIN_TRY(fin_image_create(p->width, p->height, WHITE, &img));
    FIN_TRY(fin_font_open(NULL, &font));
    /* Sizes scale with the image: 800 x 600 gives 15 px text. */
    double unit = fmax(1.0, fmin(p->width / 800.0, p->height / 600.0));
    int fs = (int)lround(15 * unit), fs_title = (int)lround(18 * unit);
    fin_text_extent ext;
    FIN_TRY(fin_text_measure(font, fs, "0", &ext));
    int line_h = ext.ascent + ext.descent;

    auto_range(p, 0);
    auto_range(p, 1);
    double tx[64], ty[64];
    int minor_x, minor_y;
    int ntx = ticks(p, 0, tx, 64, &minor_x), nty = ticks(p, 1, ty, 64, &minor_y);
    char buf[64];
    int ylab_w = 0;
    for (int i = 0; i < nty; ++i) {
        axis_tick_label(p, 1, ty[i], buf, sizeof buf);
        FIN_TRY(fin_text_measure(font, fs, buf, &ext));
        ylab_w = ext.width > ylab_w ? ext.width : ylab_w;
    }
    p->left = (int)(12 * unit) + (p->axis[1].label ? line_h + (int)(8 * unit) : 0) + ylab_w +
              (int)(10 * unit);
    p->right = p->width - 1 - (int)(24 * unit);
    p->top = (int)(14 * unit) + (p->title ? fs_title + (int)(16 * unit) : 0);
    p->bottom = p->height - 1 - (int)(14 * unit) - line_h - (int)(8 * unit) -
                (p->axis[0].label ? line_h + (int)(6 * unit) : 0);
    if (p->right - p->left < 40 || p->bottom - p->top < 40)
        FIN_TRY(fin_error(FIN_ERR_USAGE, "plot of %d x %d pixels too small for its labels", p->width,
                          p->height));
    p->rendered = 1;
    clip_rect full = {0, 0, p->width - 1, p->height - 1};
    clip_rect area = {p->left, p->top, p->right, p->bottom};

    /* Grid and ticks. */
    for (int i = 0; i < ntx; ++i) {
        int x = (int)lround(px_of(p, tx[i]));
        fin_image_fill_rect(img, x, p->top, 1, p->bottom - p->top, GRID);
        fin_image_fill_rect(img, x, p->bottom, 1, (int)(6 * unit), BLACK);
        int decade = !p->axis[0].log_scale || fabs(log10(tx[i]) - lround(log10(tx[i]))) < 1e-9;
        if (!decade && ntx > 9)
            continue; /* label only the decades when crowded */
        axis_tick_label(p, 0, tx[i], buf, sizeof buf);
        FIN_TRY(fin_text_measure(font, fs, buf, &ext));
        int lx = x - ext.width / 2; /* kept inside the image */
        lx = lx + ext.width > p->width - 2 ? p->width - 2 - ext.width : lx;
        lx = lx < 2 ? 2 : lx;
        FIN_TRY(text(img, font, fs, buf, lx, p->bottom + (int)(8 * unit), BLACK, 0));
    }
    for (int i = 0; i < nty; ++i) {
        int y = (int)lround(py_of(p, ty[i]));
        fin_image_fill_rect(img, p->left, y, p->right - p->left, 1, GRID);
        fin_image_fill_rect(img, p->left - (int)(6 * unit), y, (int)(6 * unit), 1, BLACK);
        axis_tick_label(p, 1, ty[i], buf, sizeof buf);
        FIN_TRY(fin_text_measure(font, fs, buf, &ext));
        FIN_TRY(text(img, font, fs, buf, p->left - (int)(9 * unit) - ext.width, y - line_h / 2,
                     BLACK, 0));
    }
    (void)minor_x;
    (void)minor_y;
    /* Series, clipped to the plot area. */
    for (size_t s = 0; s < p->n_series; ++s)
        FIN_TRY(draw_series(p, img, &area, &p->series[s], PALETTE[s % 6], unit));
    /* Axes box (over the data). */
    fin_image_fill_rect(img, p->left, p->top, p->right - p->left + 1, 1, BLACK);
    fin_image_fill_rect(img, p->left, p->bottom, p->right - p->left + 1, 1, BLACK);
    fin_image_fill_rect(img, p->left, p->top, 1, p->bottom - p->top + 1, BLACK);
    fin_image_fill_rect(img, p->right, p->top, 1, p->bottom - p->top + 1, BLACK);
    /* Labels and title. */
    if (p->axis[0].label) {
        FIN_TRY(fin_text_measure(font, fs, p->axis[0].label, &ext));
        FIN_TRY(text(img, font, fs, p->axis[0].label, (p->left + p->right - ext.width) / 2,
                     p->bottom + (int)(14 * unit) + line_h, BLACK, 0));
    }
    if (p->axis[1].label) {
        FIN_TRY(fin_text_measure(font, fs, p->axis[1].label, &ext));
        FIN_TRY(text(img, font, fs, p->axis[1].label, (int)(10 * unit),
                     (p->top + p->bottom - ext.width) / 2, BLACK, 1));
    }
    if (p->title) {
        /* A title wider than the image is set smaller (down to 60 %) rather than cut. */
        int size = fs_title;
        FIN_TRY(fin_text_measure(font, size, p->title, &ext));
        while (ext.width > p->width - (int)(16 * unit) && size > (fs_title * 3) / 5) {
            --size;
            FIN_TRY(fin_text_measure(font, size, p->title, &ext));
        }
        FIN_TRY(text(img, font, size, p->title, (p->width - ext.width) / 2, (int)(10 * unit), BLACK, 0));
    }
    /* Point labels (scatter series that have them): small text beside the point, at
     * the first of eight places (right/left, above/below, then further out) that
     * overlaps no label placed before; the first place inside the area when all
     * overlap. */
    int fs_point = (int)lround(12 * unit), n_boxes = 0;
    int boxes[256][4]; /* x0 y0 x1 y1 of the labels drawn */
    for (size_t s = 0; s < p->n_series; ++s) {
        const plot_series *ser = &p->series[s];
        if (!ser->point_labels)
            continue;
        for (size_t i = 0; i < ser->n; ++i) {
            if (!ser->point_labels[i] || !usable(p, 0, ser->x[i]) || !usable(p, 1, ser->y[i]))
                continue;
            double qx = px_of(p, ser->x[i]), qy = py_of(p, ser->y[i]);
            if (qx < p->left || qx > p->right || qy < p->top || qy > p->bottom)
                continue;
            FIN_TRY(fin_text_measure(font, fs_point, ser->point_labels[i], &ext));
            int h = ext.ascent + ext.descent, lx = (int)lround(qx + 8 * unit), ly = (int)lround(qy - 4 * unit) - h;
            int first = 1; /* lx, ly: right of and above the point until a place fits */
            for (int place = 0; place < 8; ++place) {
                int right = place % 2 == 0, above = (place / 2) % 2 == 0, far = place / 4;
                int cx = right ? (int)lround(qx + 8 * unit) : (int)lround(qx - 8 * unit) - ext.width;
                int cy = above ? (int)lround(qy - 4 * unit) - h - far * h : (int)lround(qy + 4 * unit) + far * h;
                if (cx + ext.width > p->right - 2 || cx < p->left + 2 || cy < p->top + 2 ||
                    cy + h > p->bottom - 2)
                    continue;
                int clash = 0;
                for (int b = 0; b < n_boxes && !clash; ++b)
                    clash = cx < boxes[b][2] && cx + ext.width > boxes[b][0] && cy < boxes[b][3] &&
                            cy + h > boxes[b][1];
                if (first || !clash) {
                    lx = cx;
                    ly = cy;
                    first = 0;
                }
                if (!clash)
                    break;
            }
            if (n_boxes < 256) {
                boxes[n_boxes][0] = lx;
                boxes[n_boxes][1] = ly;
                boxes[n_boxes][2] = lx + ext.width;
                boxes[n_boxes][3] = ly + h;
                ++n_boxes;
            }
            FIN_TRY(text(img, font, fs_point, ser->point_labels[i], lx, ly, GREY, 0));
        }
    }
    /* Legend, top right inside the plot area. */
    int entries = 0, legend_w = 0;
    for (size_t s = 0; s < p->n_series; ++s) {
        const plot_series *ser = &p->series[s];
        if (!ser->label)
            continue;
        FIN_TRY(fin_text_measure(font, fs, ser->label, &ext));
        legend_w = ext.width > legend_w ? ext.width : legend_w;
        ++entries;
        if (ser->pareto) {
            snprintf(buf, sizeof buf, "Pareto front");
            FIN_TRY(fin_text_measure(font, fs, buf, &ext));
            legend_w = ext.width > legend_w ? ext.width : legend_w;
            ++entries;
        }
    }
    if (entries > 0) {
        int pad = (int)(8 * unit), sample = (int)(28 * unit), row = line_h + (int)(4 * unit);
        int w = pad * 3 + sample + legend_w, h = pad * 2 + row * entries;
        /* The corner of the plot area that hides the fewest data points (and bands). */
        int best = 0, best_hidden = -1;
        for (int corner = 0; corner < 4; ++corner) {
            int cx = corner & 1 ? p->left + (int)(8 * unit) : p->right - w - (int)(8 * unit);
            int cy = corner & 2 ? p->bottom - h - (int)(8 * unit) : p->top + (int)(8 * unit);
            int hidden = 0;
            for (size_t s = 0; s < p->n_series; ++s) {
                const plot_series *ser = &p->series[s];
                for (size_t i = 0; i < ser->n; ++i) {
                    if (!usable(p, 0, ser->x[i]))
                        continue;
                    double qx = px_of(p, ser->x[i]);
                    const double ys[3] = {ser->y[i], ser->lo ? ser->lo[i] : (double)NAN,
                                           ser->hi ? ser->hi[i] : (double)NAN};
                    for (int k = 0; k < 3; ++k) {
                        if (!usable(p, 1, ys[k]))
                            continue;
                        double qy = py_of(p, ys[k]);
                        hidden += qx >= cx - 10 * unit && qx <= cx + w + 10 * unit && qy >= cy - 10 * unit &&
                                  qy <= cy + h + 10 * unit;
                    }
                }
            }
            if (best_hidden < 0 || hidden < best_hidden) {
                best = corner;
                best_hidden = hidden;
            }
        }
        int x0 = best & 1 ? p->left + (int)(8 * unit) : p->right - w - (int)(8 * unit);
        int y0 = best & 2 ? p->bottom - h - (int)(8 * unit) : p->top + (int)(8 * unit);
        fin_image_fill_rect(img, x0, y0, w, h, WHITE);
        fin_image_fill_rect(img, x0, y0, w, 1, GREY);
        fin_image_fill_rect(img, x0, y0 + h - 1, w, 1, GREY);
        fin_image_fill_rect(img, x0, y0, 1, h, GREY);
        fin_image_fill_rect(img, x0 + w - 1, y0, 1, h, GREY);
        int y = y0 + pad;
        for (size_t s = 0; s < p->n_series; ++s) {
            const plot_series *ser = &p->series[s];
            if (!ser->label)
                continue;
            const unsigned char *rgb = PALETTE[s % 6];
            double cy = y + row / 2.0, sx = x0 + pad;
            if (ser->type == SERIES_LINE) {
                if (ser->lo)
                    draw_band(img, &full, sx, cy - row * 0.35, cy + row * 0.35, sx + sample,
                              cy - row * 0.35, cy + row * 0.35, rgb);
                draw_segment(img, &full, sx, cy, sx + sample, cy, 2.0 * unit, rgb);
            }
            draw_disc(img, &full, sx + sample / 2.0, cy, 3.5 * unit, 0.0, rgb);
            FIN_TRY(text(img, font, fs, ser->label, x0 + 2 * pad + sample, y + (row - line_h) / 2,
                         BLACK, 0));
            y += row;
            if (ser->pareto) {
                cy = y + row / 2.0;
                draw_disc(img, &full, sx + sample / 2.0, cy, 6.5 * unit, 1.6 * unit, BLACK);
                FIN_TRY(text(img, font, fs, "Pareto front", x0 + 2 * pad + sample,
                             y + (row - line_h) / 2, BLACK, 0));
                y += row;
            }
        }
    }
    *out = img;
    img = NULL;
cleanup:
    fin_image_destroy(&img);
    fin_font_close(&font);
    return status;
}

int fin_plot_write_png(fin_plot *plot, const char *path)
{
    fin_image *img = NULL;
    int status = fin_plot_render(plot, &img);
    if (status == FIN_OK)
        status = fin_png_write(img, path, NULL);
    fin_image_destroy(&img);
    return status;
}
