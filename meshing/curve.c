/* curve.c: cubic-spline curves by arc length (see curve.h).
 *
 * Spline: GSL's gsl_interp_cspline_periodic (closed) / gsl_interp_cspline
 * (natural, open) per coordinate over the chord-length parameter.
 * Arc length: 5-point Gauss-Legendre on each of SUBDIV sub-intervals of a knot
 * interval; |c'| is the square root of a quartic there, so the rule is exact
 * to about 1e-13 relative on the sub-interval sizes used (checked in
 * tests/meshing/test_curve.c against the circle's 2 pi r to 1e-10).
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#include "curve.h"

#include "geom.h"
#include "log.h"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_spline.h>
#include <math.h>
#include <string.h>

enum { SUBDIV = 16 };

struct fin_curve {
    int closed;
    size_t n;           /* control points */
    double *control;    /* 3*n, mm */
    double *knots;      /* n (+1 closed) chord-length parameters, mm */
    double period;      /* parameter length (last knot), mm */
    gsl_spline *spline[3];
    gsl_interp_accel *accel[3];
    size_t n_table;     /* table samples */
    double *table_t;    /* parameter at sample, mm */
    double *table_s;    /* arc length at sample, mm */
    double *table_x;    /* 3*n_table sample positions, mm */
    double length;      /* mm */
};

static const double gauss_x[5] = {-0.9061798459386640, -0.5384693101056831, 0.0,
                                  0.5384693101056831, 0.9061798459386640};
static const double gauss_w[5] = {0.2369268850561891, 0.4786286704993665, 0.5688888888888889,
                                  0.4786286704993665, 0.2369268850561891};

static double wrap_parameter(const fin_curve *c, double t)
{
    if (c->closed) {
        t = fmod(t, c->period);
        if (t < 0)
            t += c->period;
    } else {
        if (t < 0)
            t = 0;
        if (t > c->period)
            t = c->period;
    }
    return t;
}

/* Position, first and second derivative with respect to t at parameter t. */
static void curve_eval(const fin_curve *c, double t, double x[3], double d1[3], double d2[3])
{
    t = wrap_parameter(c, t);
    for (int k = 0; k < 3; k++) {
        double v = 0, dv = 0, ddv = 0;
        gsl_spline_eval_e(c->spline[k], t, c->accel[k], &v);
        gsl_spline_eval_deriv_e(c->spline[k], t, c->accel[k], &dv);
        gsl_spline_eval_deriv2_e(c->spline[k], t, c->accel[k], &ddv);
        if (x)
            x[k] = v;
        if (d1)
            d1[k] = dv;
        if (d2)
            d2[k] = ddv;
    }
}

static double speed(const fin_curve *c, double t)
{
    double d[3];
    curve_eval(c, t, NULL, d, NULL);
    return sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
}

/* Arc length between parameters a <= b inside one sub-interval (Gauss-Legendre). */
static double arc_piece(const fin_curve *c, double a, double b)
{
    double half = 0.5 * (b - a), mid = 0.5 * (a + b), sum = 0;
    for (int g = 0; g < 5; g++)
        sum += gauss_w[g] * speed(c, mid + half * gauss_x[g]);
    return half * sum;
}

int fin_curve_create(const double *points, size_t n, int closed, const char *where, fin_curve **out)
{
    int status = FIN_OK;
    fin_curve *c = NULL;
    double *values = NULL;
    *out = NULL;
    gsl_set_error_handler_off();
    for (size_t i = 0; i < 3 * n; i++)
        if (!isfinite(points[i]))
            return fin_error(FIN_ERR_INPUT, "%s: control point %zu: coordinate is not finite", where,
                             i / 3 + 1);
    /* A closed curve given with its first point repeated at the end. */
    if (closed && n > 1) {
        const double *a = points, *b = points + 3 * (n - 1);
        if (a[0] == b[0] && a[1] == b[1] && a[2] == b[2])
            n--;
    }
    if (n < 3)
        return fin_error(FIN_ERR_INPUT, "%s: a curve needs at least 3 control points, got %zu", where,
                         n);
    c = fin_calloc(1, sizeof *c);
    if (!c)
        return fin_error(FIN_ERR_MEMORY, "out of memory for a curve");
    c->closed = closed ? 1 : 0;
    c->n = n;
    size_t n_knots = closed ? n + 1 : n;
    c->control = fin_malloc(3 * n * sizeof *c->control);
    c->knots = fin_malloc(n_knots * sizeof *c->knots);
    values = fin_malloc(n_knots * sizeof *values);
    if (!c->control || !c->knots || !values)
        FIN_TRY(fin_error(FIN_ERR_MEMORY, "out of memory for a curve"));
    memcpy(c->control, points, 3 * n * sizeof *points);
    c->knots[0] = 0;
    for (size_t i = 1; i < n_knots; i++) {
        const double *a = points + 3 * (i - 1), *b = points + 3 * (i % n);
        double d = sqrt((b[0] - a[0]) * (b[0] - a[0]) + (b[1] - a[1]) * (b[1] - a[1]) +
                        (b[2] - a[2]) * (b[2] - a[2]));
        if (!(d > 0))
            FIN_TRY(fin_error(FIN_ERR_INPUT, "%s: control points %zu and %zu coincide", where, i,
                              i % n + 1));
        c->knots[i] = c->knots[i - 1] + d;
    }
    c->period = c->knots[n_knots - 1];
    for (int k = 0; k < 3; k++) {
        c->spline[k] = gsl_spline_alloc(closed ? gsl_interp_cspline_periodic : gsl_interp_cspline,
                                        n_knots);
        c->accel[k] = gsl_interp_accel_alloc();
        if (!c->spline[k] || !c->accel[k])
            FIN_TRY(fin_error(FIN_ERR_MEMORY, "out of memory for a spline"));
        for (size_t i = 0; i < n_knots; i++)
            values[i] = points[3 * (i % n) + (size_t)k];
        if (gsl_spline_init(c->spline[k], c->knots, values, n_knots) != GSL_SUCCESS)
            FIN_TRY(fin_error(FIN_ERR_NUMERIC, "%s: spline through the control points failed", where));
    }
    /* Arc-length table. */
    size_t n_int = n_knots - 1;
    c->n_table = n_int * SUBDIV + 1;
    c->table_t = fin_malloc(c->n_table * sizeof *c->table_t);
    c->table_s = fin_malloc(c->n_table * sizeof *c->table_s);
    c->table_x = fin_malloc(3 * c->n_table * sizeof *c->table_x);
    if (!c->table_t || !c->table_s || !c->table_x)
        FIN_TRY(fin_error(FIN_ERR_MEMORY, "out of memory for a curve table"));
    size_t k = 0;
    for (size_t i = 0; i < n_int; i++)
        for (int j = 0; j < SUBDIV; j++, k++)
            c->table_t[k] = c->knots[i] + (c->knots[i + 1] - c->knots[i]) * j / SUBDIV;
    c->table_t[k] = c->period;
    c->table_s[0] = 0;
    for (k = 1; k < c->n_table; k++)
        c->table_s[k] = c->table_s[k - 1] + arc_piece(c, c->table_t[k - 1], c->table_t[k]);
    for (k = 0; k < c->n_table; k++)
        curve_eval(c, c->table_t[k], c->table_x + 3 * k, NULL, NULL);
    c->length = c->table_s[c->n_table - 1];
    if (!(c->length > 0) || !isfinite(c->length))
        FIN_TRY(fin_error(FIN_ERR_NUMERIC, "%s: curve length is not positive", where));
    *out = c;
    c = NULL;
cleanup:
    fin_free(values);
    fin_curve_destroy(&c);
    return status;
}

void fin_curve_destroy(fin_curve **curve)
{
    if (!curve || !*curve)
        return;
    fin_curve *c = *curve;
    for (int k = 0; k < 3; k++) {
        if (c->spline[k])
            gsl_spline_free(c->spline[k]);
        if (c->accel[k])
            gsl_interp_accel_free(c->accel[k]);
    }
    fin_free(c->control);
    fin_free(c->knots);
    fin_free(c->table_t);
    fin_free(c->table_s);
    fin_free(c->table_x);
    fin_free(c);
    *curve = NULL;
}

int fin_curve_closed(const fin_curve *curve) { return curve->closed; }
double fin_curve_length(const fin_curve *curve) { return curve->length; }
size_t fin_curve_control_count(const fin_curve *curve) { return curve->n; }
const double *fin_curve_control_point(const fin_curve *curve, size_t i)
{
    return curve->control + 3 * i;
}
double fin_curve_control_arclength(const fin_curve *curve, size_t i)
{
    return curve->table_s[i * SUBDIV];
}

/* Arc length at parameter t (t in [0, period]). */
static double arclength_at(const fin_curve *c, double t)
{
    size_t lo = 0, hi = c->n_table - 1;
    while (hi - lo > 1) {
        size_t mid = (lo + hi) / 2;
        if (c->table_t[mid] <= t)
            lo = mid;
        else
            hi = mid;
    }
    return c->table_s[lo] + arc_piece(c, c->table_t[lo], t);
}

/* Parameter at arc length s in [0, length]: bracket from the table, then Newton. */
static double parameter_at(const fin_curve *c, double s)
{
    size_t lo = 0, hi = c->n_table - 1;
    while (hi - lo > 1) {
        size_t mid = (lo + hi) / 2;
        if (c->table_s[mid] <= s)
            lo = mid;
        else
            hi = mid;
    }
    double a = c->table_t[lo], b = c->table_t[hi];
    double sa = c->table_s[lo], sb = c->table_s[hi];
    const double t_lo = a;
    double t = sb > sa ? a + (b - a) * (s - sa) / (sb - sa) : a;
    for (int it = 0; it < 50; it++) {
        double f = sa + arc_piece(c, t_lo, t) - s;
        if (fabs(f) < 1e-14 * (1 + c->length))
            break;
        if (f > 0)
            b = t;
        else
            a = t;
        double v = speed(c, t);
        double next = v > 0 ? t - f / v : 0.5 * (a + b);
        if (!(next > a && next < b))
            next = 0.5 * (a + b);
        if (next == t)
            break;
        t = next;
    }
    return t;
}

void fin_curve_point_at(const fin_curve *curve, double s, double point[3], double tangent[3])
{
    if (curve->closed) {
        s = fmod(s, curve->length);
        if (s < 0)
            s += curve->length;
    } else {
        if (s < 0)
            s = 0;
        if (s > curve->length)
            s = curve->length;
    }
    double t = parameter_at(curve, s), d[3];
    curve_eval(curve, t, point, d, NULL);
    if (tangent) {
        double v = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        for (int k = 0; k < 3; k++)
            tangent[k] = v > 0 ? d[k] / v : 0;
    }
}

static double dist2(const double *a, const double *b)
{
    return (a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]);
}

/* Minimise |c(t)-p|^2 over [a, b] starting from t0: safeguarded Newton on g = (c-p).c'. */
static double refine_projection(const fin_curve *c, const double p[3], double a, double b, double t0)
{
    double t = t0;
    for (int it = 0; it < 60; it++) {
        double x[3], d1[3], d2[3];
        curve_eval(c, t, x, d1, d2);
        double g = 0, h = 0;
        for (int k = 0; k < 3; k++) {
            g += (x[k] - p[k]) * d1[k];
            h += d1[k] * d1[k] + (x[k] - p[k]) * d2[k];
        }
        if (g > 0)
            b = t;
        else
            a = t;
        double next = h > 0 ? t - g / h : 0.5 * (a + b);
        if (!(next >= a && next <= b))
            next = 0.5 * (a + b);
        if (fabs(next - t) < 1e-14 * (1 + c->period)) {
            t = next;
            break;
        }
        t = next;
    }
    return t;
}

void fin_curve_project(const fin_curve *curve, const double p[3], double *s, double *distance,
                       double closest[3])
{
    const fin_curve *c = curve;
    /* The three best table samples (a point near a cusp-like bend may have two basins). */
    size_t best[3] = {0, 0, 0};
    double bd[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL};
    size_t n_samples = c->closed ? c->n_table - 1 : c->n_table;
    for (size_t k = 0; k < n_samples; k++) {
        double d = dist2(c->table_x + 3 * k, p);
        if (d < bd[2]) {
            int j = 2;
            while (j > 0 && d < bd[j - 1]) {
                bd[j] = bd[j - 1];
                best[j] = best[j - 1];
                j--;
            }
            bd[j] = d;
            best[j] = k;
        }
    }
    double best_t = c->table_t[best[0]], best_d = HUGE_VAL;
    for (int j = 0; j < 3 && j < (int)n_samples; j++) {
        size_t k = best[j];
        double a, b;
        if (c->closed) {
            a = k > 0 ? c->table_t[k - 1] : c->table_t[n_samples - 1] - c->period;
            b = c->table_t[k + 1];
        } else {
            a = k > 0 ? c->table_t[k - 1] : 0;
            b = k + 1 < c->n_table ? c->table_t[k + 1] : c->period;
        }
        double t = refine_projection(c, p, a, b, c->table_t[k]);
        double x[3];
        curve_eval(c, t, x, NULL, NULL);
        double d = dist2(x, p);
        if (d < best_d) {
            best_d = d;
            best_t = wrap_parameter(c, t);
        }
    }
    if (s)
        *s = arclength_at(c, best_t);
    if (distance)
        *distance = sqrt(best_d);
    if (closest)
        curve_eval(c, best_t, closest, NULL, NULL);
}

void fin_curve_centroid(const fin_curve *curve, double centroid[3])
{
    const fin_curve *c = curve;
    double sum[3] = {0, 0, 0}, w = 0;
    for (size_t k = 0; k + 1 < c->n_table; k++) {
        double l = c->table_s[k + 1] - c->table_s[k];
        for (int j = 0; j < 3; j++)
            sum[j] += 0.5 * l * (c->table_x[3 * k + (size_t)j] + c->table_x[3 * (k + 1) + (size_t)j]);
        w += l;
    }
    for (int j = 0; j < 3; j++)
        centroid[j] = w > 0 ? sum[j] / w : 0;
}

void fin_curve_vector_area(const fin_curve *curve, double area[3])
{
    const fin_curve *c = curve;
    double o[3];
    fin_curve_centroid(c, o);
    area[0] = area[1] = area[2] = 0;
    size_t m = c->n_table; /* closed: last sample equals the first */
    for (size_t k = 0; k < m; k++) {
        const double *a = c->table_x + 3 * k, *b = c->table_x + 3 * ((k + 1) % m);
        double u[3] = {a[0] - o[0], a[1] - o[1], a[2] - o[2]};
        double v[3] = {b[0] - o[0], b[1] - o[1], b[2] - o[2]};
        area[0] += 0.5 * (u[1] * v[2] - u[2] * v[1]);
        area[1] += 0.5 * (u[2] * v[0] - u[0] * v[2]);
        area[2] += 0.5 * (u[0] * v[1] - u[1] * v[0]);
    }
}

double fin_curve_forward_distance(const fin_curve *curve, double a, double b)
{
    double d = b - a;
    if (curve->closed) {
        d = fmod(d, curve->length);
        if (d < 0)
            d += curve->length;
    }
    return d;
}

/* 2D segment crossing test (proper or touching). */
static int segments_cross(const double *p1, const double *p2, const double *q1, const double *q2)
{
    double d1x = p2[0] - p1[0], d1y = p2[1] - p1[1], d2x = q2[0] - q1[0], d2y = q2[1] - q1[1];
    double den = d1x * d2y - d1y * d2x;
    if (den == 0)
        return 0;
    double ex = q1[0] - p1[0], ey = q1[1] - p1[1];
    double u = (ex * d2y - ey * d2x) / den, v = (ex * d1y - ey * d1x) / den;
    return u >= 0 && u <= 1 && v >= 0 && v <= 1;
}

int fin_curve_check_simple(const fin_curve *curve, const char *where)
{
    const fin_curve *c = curve;
    /* Best-fit plane of the samples (smallest principal axis). */
    double normal[3], centre[3];
    FIN_CALL(fin_geom_best_fit_plane(c->n_table, c->table_x, centre, normal));
    double nn = sqrt(normal[0] * normal[0] + normal[1] * normal[1] + normal[2] * normal[2]);
    if (!(nn > 0))
        return FIN_OK;
    for (int k = 0; k < 3; k++)
        normal[k] /= nn;
    double e1[3] = {1, 0, 0};
    if (fabs(normal[0]) > 0.9)
        e1[0] = 0, e1[1] = 1;
    double dot = e1[0] * normal[0] + e1[1] * normal[1] + e1[2] * normal[2];
    for (int k = 0; k < 3; k++)
        e1[k] -= dot * normal[k];
    double l1 = sqrt(e1[0] * e1[0] + e1[1] * e1[1] + e1[2] * e1[2]);
    for (int k = 0; k < 3; k++)
        e1[k] /= l1;
    double e2[3] = {normal[1] * e1[2] - normal[2] * e1[1], normal[2] * e1[0] - normal[0] * e1[2],
                    normal[0] * e1[1] - normal[1] * e1[0]};
    size_t m = c->n_table;
    double *uv = fin_malloc(2 * m * sizeof *uv);
    if (!uv)
        return fin_error(FIN_ERR_MEMORY, "out of memory checking a curve");
    for (size_t k = 0; k < m; k++) {
        const double *x = c->table_x + 3 * k;
        uv[2 * k] = x[0] * e1[0] + x[1] * e1[1] + x[2] * e1[2];
        uv[2 * k + 1] = x[0] * e2[0] + x[1] * e2[1] + x[2] * e2[2];
    }
    size_t segs = m - 1;
    int status = FIN_OK;
    for (size_t i = 0; i < segs && status == FIN_OK; i++)
        for (size_t j = i + 2; j < segs; j++) {
            if (c->closed && i == 0 && j == segs - 1)
                continue; /* adjacent across the closure */
            if (segments_cross(uv + 2 * i, uv + 2 * (i + 1), uv + 2 * j, uv + 2 * (j + 1))) {
                status = fin_error(FIN_ERR_INPUT,
                                   "%s: the curve crosses itself (near arc length %.2f mm and %.2f mm)",
                                   where, c->table_s[i], c->table_s[j]);
                break;
            }
        }
    fin_free(uv);
    return status;
}
