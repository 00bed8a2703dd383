/* edge_slide.c: the free edge held on its curve and free to slide along it
 * (the pull f = k (P(x) - x) and its tangent: edge_slide.h).
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#include "edge_slide.h"

#include "geom.h"
#include "loads.h"
#include "log.h"
#include "sparse.h"
#include "stats.h"

#include <math.h>
#include <string.h>

double fin_edge_slide_pull(const double *segments, size_t n_segments, const double x[3], double k,
                           double f[3], double K[9])
{
    double best = INFINITY, foot[3] = {x[0], x[1], x[2]}, t[3] = {0.0, 0.0, 0.0};
    int inside = 0;
    for (size_t s = 0; s < n_segments; s++) {
        const double *a = segments + 6 * s, *b = a + 3;
        double d[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, xa[3] = {x[0] - a[0], x[1] - a[1], x[2] - a[2]};
        double dd = fin_geom_dot(d, d);
        double u = dd > 0.0 ? fin_geom_dot(xa, d) / dd : 0.0;
        int interior = u > 0.0 && u < 1.0;
        u = fmin(fmax(u, 0.0), 1.0);
        double p[3] = {a[0] + u * d[0], a[1] + u * d[1], a[2] + u * d[2]};
        double r2 = fin_geom_distance2(p, x);
        if (r2 < best) {
            best = r2;
            memcpy(foot, p, sizeof foot);
            inside = interior;
            double len = sqrt(dd);
            for (int i = 0; i < 3; i++)
                t[i] = len > 0.0 ? d[i] / len : 0.0;
        }
    }
    for (int i = 0; i < 3; i++)
        f[i] = k * (foot[i] - x[i]);
    if (K)
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++)
                K[3 * i + j] = k * ((i == j ? 1.0 : 0.0) - (inside ? t[i] * t[j] : 0.0));
    return n_segments > 0 ? sqrt(best) : 0.0;
}

void fin_edge_slide_destroy(fin_edge_slide **slide)
{
    if (!slide || !*slide)
        return;
    fin_free((*slide)->node);
    fin_free((*slide)->stiffness);
    fin_free((*slide)->start);
    fin_free((*slide)->segments);
    fin_free(*slide);
    *slide = NULL;
}

/* The common part of both modes: the curve through X + u at the free-edge
 * segments' end nodes, u = @p curve_u (3 per point; the annulus ends: the
 * annulus motion), or with @p curve_u NULL the prescribed mode's prescribed
 * displacement; each free-edge node off the annulus pulled with
 * k = scale * penalty * A_node.  Prescribed mode: the node must be prescribed
 * and is released; curve mode: it must be free already. */
static int build(fin_model *model, const fin_mesh *mesh, const double *curve_u, double penalty, double scale,
                 fin_edge_slide **out)
{
    const int release = curve_u == NULL;
    int status = FIN_OK;
    int64_t *seg = NULL;
    int *fe = NULL, *an = NULL;
    double *area = NULL;
    size_t n_seg = 0, n_fe = 0, n_an = 0;
    fin_edge_slide *s = fin_calloc(1, sizeof *s);
    *out = NULL;
    if (!s)
        return fin_error(FIN_ERR_MEMORY, "sliding free edge: out of memory");
    FIN_TRY(fin_loads_free_edge_segments(mesh, &seg, &n_seg));
    if (n_seg == 0) {
        status = fin_error(FIN_ERR_INPUT, "[enforce] free_edge = slide: the mesh has no free-edge segment "
                                          "(boundary edges of nodes tagged free_edge)");
        goto cleanup;
    }
    FIN_TRY(fin_loads_tagged_nodes(mesh, "free_edge", &fe, &n_fe));
    FIN_TRY(fin_loads_tagged_nodes(mesh, "annulus", &an, &n_an));
    s->segments = fin_malloc(6 * n_seg * sizeof *s->segments);
    s->node = fin_malloc(n_fe * sizeof *s->node + 1);
    s->stiffness = fin_malloc(n_fe * sizeof *s->stiffness + 1);
    s->start = fin_malloc(3 * n_fe * sizeof *s->start + 1);
    area = fin_malloc(mesh->n_points * sizeof *area);
    if (!s->segments || !s->node || !s->stiffness || !s->start || !area) {
        status = fin_error(FIN_ERR_MEMORY, "sliding free edge: out of memory");
        goto cleanup;
    }
    /* the curve's end nodes on the annulus are where the annulus motion puts them */
    s->n_segments = n_seg;
    for (size_t i = 0; i < n_seg; i++)
        for (int end = 0; end < 2; end++) {
            size_t a = (size_t)seg[2 * i + (size_t)end];
            for (size_t k = 0; k < 3; k++) {
                double u = release || an[a] ? model->prescribed[6 * a + k] : curve_u[3 * a + k];
                s->segments[6 * i + 3 * (size_t)end + k] = model->X[3 * a + k] + u;
            }
        }
    fin_mesh_node_areas(mesh, NULL, area);
    for (size_t a = 0; a < mesh->n_points; a++) {
        if (!fe[a] || an[a])
            continue;
        int free_dofs = (model->eq[6 * a] >= 0) + (model->eq[6 * a + 1] >= 0) + (model->eq[6 * a + 2] >= 0);
        if (release && free_dofs > 0) {
            status = fin_error(FIN_ERR_INPUT, "[enforce] free_edge = slide: free-edge node %zu is not prescribed "
                                              "([loads] prescribed_free_edge = yes and --free-edge FILE)", a);
            goto cleanup;
        }
        if (!release && free_dofs < 3) {
            status = fin_error(FIN_ERR_INPUT, "[enforce] free_edge = slide: free-edge node %zu has a fixed "
                                              "translation: it cannot be pulled onto the curve", a);
            goto cleanup;
        }
        size_t i = s->n_nodes++;
        s->node[i] = (int64_t)a;
        s->stiffness[i] = scale * penalty * area[a];
        for (int k = 0; k < 3; k++) {
            size_t dof = 6 * a + (size_t)k;
            s->start[3 * i + (size_t)k] = model->X[3 * a + (size_t)k] +
                                          (release ? model->prescribed[dof] : model->state[dof]);
            if (release) {
                model->eq[dof] = 0; /* free again (fin_model_finalize numbers it) */
                model->prescribed[dof] = 0.0;
            }
        }
    }
    if (s->n_nodes == 0)
        status = fin_error(FIN_ERR_INPUT, "[enforce] free_edge = slide: no free-edge node off the annulus");
cleanup:
    fin_free(seg);
    fin_free(fe);
    fin_free(an);
    fin_free(area);
    if (status == FIN_OK)
        *out = s;
    else
        fin_edge_slide_destroy(&s);
    return status;
}

int fin_edge_slide_create(fin_model *model, const fin_mesh *mesh, double penalty, double scale,
                          fin_edge_slide **out)
{
    /* the curve: the segments' end nodes where the forward run put them (every
     * free-edge node is constrained: prescribed edge, or annulus) */
    return build(model, mesh, NULL, penalty, scale, out);
}

int fin_edge_slide_create_curve(fin_model *model, const fin_mesh *mesh, const double *curve_displacement,
                                double penalty, double scale, int ramp, fin_edge_slide **out)
{
    if (!curve_displacement)
        return fin_error(FIN_ERR_INTERNAL, "sliding free edge: the curve mode needs the curve's displacement");
    int status = build(model, mesh, curve_displacement, penalty, scale, out);
    if (status == FIN_OK)
        (*out)->ramp = ramp;
    return status;
}

int fin_edge_slide_assemble(void *slide, const fin_model *model, const double *state, double time,
                            double *R, int tangent)
{
    fin_edge_slide *s = slide;
    /* the prescribed mode starts on the curve: not ramped; the curve mode ramps k */
    double ramp = s->ramp ? fmin(fmax(time, 0.0), 1.0) : 1.0;
    for (size_t i = 0; i < s->n_nodes; i++) {
        size_t a = (size_t)s->node[i];
        double x[3], f[3], K[9];
        int64_t eq[3];
        for (int k = 0; k < 3; k++) {
            x[k] = model->X[3 * a + (size_t)k] + state[6 * a + (size_t)k];
            eq[k] = model->eq[6 * a + (size_t)k];
        }
        fin_edge_slide_pull(s->segments, s->n_segments, x, ramp * s->stiffness[i], f, tangent ? K : NULL);
        if (R)
            for (int k = 0; k < 3; k++)
                if (eq[k] >= 0)
                    R[eq[k]] -= f[k];
        if (tangent && fin_sparse_add(model->K, 3, eq, K) != FIN_OK)
            return fin_error(FIN_ERR_INTERNAL, "sliding free edge: node %zu's equations are not in the tangent "
                                               "pattern", a);
    }
    return FIN_OK;
}

void fin_edge_slide_stats(const fin_edge_slide *slide, const fin_model *model, const double *state,
                          double *distance_median, double *distance_max, double *moved_median,
                          double *moved_max)
{
    size_t n = slide->n_nodes;
    double *d = fin_malloc(2 * n * sizeof *d + 1);
    *distance_median = *distance_max = *moved_median = *moved_max = 0.0;
    if (!d)
        return;
    for (size_t i = 0; i < n; i++) {
        size_t a = (size_t)slide->node[i];
        double x[3], f[3], moved = 0.0;
        for (int k = 0; k < 3; k++) {
            x[k] = model->X[3 * a + (size_t)k] + state[6 * a + (size_t)k];
            moved += (x[k] - slide->start[3 * i + (size_t)k]) * (x[k] - slide->start[3 * i + (size_t)k]);
        }
        d[i] = fin_edge_slide_pull(slide->segments, slide->n_segments, x, 1.0, f, NULL);
        d[n + i] = sqrt(moved);
    }
    fin_stats st;
    if (fin_stats_compute(d, n, NULL, &st) == FIN_OK) {
        *distance_median = st.median;
        *distance_max = st.max;
    }
    if (fin_stats_compute(d + n, n, NULL, &st) == FIN_OK) {
        *moved_median = st.median;
        *moved_max = st.max;
    }
    fin_free(d);
}
