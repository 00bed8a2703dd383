/* annulus.c: finesse-annulus, the prescribed annular displacement of a mesh.
 *
 *     finesse-annulus --mesh MESH -o ANNULUS_DISP.vtkhdf [-c CASE.ini] [--set S.K=V]...
 *                     [--diastolic F] [--systolic F] [--commissures F] [--systolic-commissures F]
 *                     [--free-edge [--systolic-from-target T] [--systolic-annulus F]] [-v] [-q] [-h]
 *
 * For every node with point array "annulus" = 1 (finesse-loft's tag): project
 * it onto the mid-diastolic annulus curve, take its arc-length position
 * relative to the commissures (piecewise between consecutive ones) and map it
 * to the same relative position on the mid-systolic curve (annulus_map.h).
 * Output: the mesh with point array "annulus_displacement" (3 components, mm;
 * zero off the annulus).  Reports both perimeters, the annular heights, the
 * largest and median displacement and how far the nodes sat off the diastolic
 * curve, on stdout and in metadata "annulus".
 *
 * --free-edge does the same for the free edge (the paper's prescribed free-edge motion,
 * Section 3.1.3, from a free-edge curve seen at both frames): nodes with "free_edge" = 1
 * and not on the annulus, mapped from the [case] free_edge curve to systolic_free_edge
 * between the free_edge_commissures (systolic_free_edge_commissures), written as point
 * array "displacement", the array finesse-forward and finesse-enforce read with
 * --free-edge FILE; metadata "free_edge".  A systolic free edge more than 8 % shorter than
 * the diastolic one gets a warning (the prescribed edge would crush the leaflets' edge).
 * With --systolic-from-target ([case] systolic_free_edge_from_target) the systolic free
 * edge is read off the target surface instead, and the commissures are placed on it and
 * on the diastolic curve alike (surface_boundary.h).
 *
 * Files default, when a case config is given (-c), to its [case] annulus,
 * systolic_annulus, commissures and systolic_commissures.  Without systolic commissures, the
 * commissures are taken as the systolic control points with the numbers of
 * the diastolic control points they coincide with (within [mesh]
 * curve_tolerance), as for curves whose control points are the same
 * material points at both frames.
 *
 * Exit status: 0 done, 1 failure, 2 usage.
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#include "annulus_map.h"
#include "cli.h"
#include "config.h"
#include "inputs.h"
#include "lofting.h"
#include "log.h"
#include "mesh.h"
#include "surface_boundary.h"
#include "surface_io.h"

#include <jansson.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define PROGRAM "finesse-annulus"
/* A systolic free edge this much shorter than the diastolic one is warned about: on
 * TC3 (2 mm) the truth's edge, carried at the curve's 40 control points, came out 12 %
 * short and the forward that followed it failed; carried at every free-edge node, 3 %
 * short, and it converged. */
#define FREE_EDGE_SHORTENING_WARN 0.08
enum { MAX_SETS = 64 };

typedef struct annulus_ctrl {
    const char *mesh, *output, *config;
    const char *diastolic, *systolic, *commissures, *systolic_commissures, *from_target, *systolic_annulus;
    int n_sets;
    const char *sets[MAX_SETS];
    int verbosity, help, free_edge;
} annulus_ctrl;

/* What the stage maps: the [case] keys of its curves and commissures, the node tag
 * (also the metadata key), the output array and the name in messages. */
typedef struct curve_role {
    const char *curve, *systolic, *commissures, *systolic_commissures, *tag, *array, *what;
} curve_role;
static const curve_role ANNULUS_ROLE = {"annulus", "systolic_annulus", "commissures", "systolic_commissures",
                                        "annulus", "annulus_displacement", "annulus"};
static const curve_role FREE_EDGE_ROLE = {"free_edge", "systolic_free_edge", "free_edge_commissures",
                                          "systolic_free_edge_commissures", "free_edge", "displacement",
                                          "free edge"};

static void usage(FILE *stream)
{
    fprintf(stream,
            "usage: " PROGRAM " --mesh MESH -o ANNULUS_DISP.vtkhdf [-c CASE.ini] [--set S.K=V]...\n"
            "                       [--diastolic F] [--systolic F] [--commissures F]\n"
            "                       [--systolic-commissures F] [--free-edge] [-v] [-q] [-h]\n"
            "\n"
            "Annular displacement of the mesh's annulus nodes from the mid-diastolic to the\n"
            "mid-systolic annulus curve, by relative arc length between the commissures.\n"
            "  --mesh MESH          tagged mesh (finesse-loft output; point array \"annulus\")\n"
            "  -o FILE              output: the mesh with point array \"annulus_displacement\" (mm)\n"
            "  -c CASE.ini          case settings ([case] file names, [mesh] curve_tolerance)\n"
            "  --set S.K=V          override a setting (repeatable)\n"
            "  --diastolic F        mid-diastolic annulus (ClosedCurve)   default [case] annulus\n"
            "  --systolic F         mid-systolic annulus (ClosedCurve)    default [case] systolic_annulus\n"
            "  --commissures F      commissures on the diastolic annulus  default [case] commissures\n"
            "  --systolic-commissures F  on the systolic annulus          default [case] systolic_commissures,\n"
            "                       else the same control point numbers as on the diastolic curve\n"
            "  --free-edge          map the free edge instead: nodes tagged \"free_edge\" (not on the\n"
            "                       annulus), curves [case] free_edge / systolic_free_edge, commissures\n"
            "                       free_edge_commissures / systolic_free_edge_commissures; output\n"
            "                       point array \"displacement\" (for finesse-forward --free-edge)\n"
            "  --systolic-from-target T  with --free-edge: the systolic free edge is the longest boundary\n"
            "                       loop of surface T besides the annulus's, the commissures\n"
            "                       where it comes nearest it  default [case] target when [case]\n"
            "                       systolic_free_edge_from_target is on\n"
            "  --systolic-annulus F the systolic annulus for that   default [case] systolic_annulus\n"
            "                       (or [case] annulus when [loads] annulus_motion is off)\n"
            "  -v, --verbose        more detail    -q, --quiet  errors only    -h, --help  this text\n"
            "Exit status: 0 done, 1 failure, 2 usage.\n");
}

static int parse(int argc, char **argv, annulus_ctrl *c)
{
    fin_cli cli;
    fin_cli_init(&cli, PROGRAM, argc, argv);
    const char *value;
    for (const char *a; (a = fin_cli_next(&cli));) {
        const char **slot = !strcmp(a, "--mesh")                   ? &c->mesh
                            : !strcmp(a, "-o")                     ? &c->output
                            : !strcmp(a, "-c")                     ? &c->config
                            : !strcmp(a, "--diastolic")            ? &c->diastolic
                            : !strcmp(a, "--systolic")             ? &c->systolic
                            : !strcmp(a, "--commissures")          ? &c->commissures
                            : !strcmp(a, "--systolic-commissures") ? &c->systolic_commissures
                            : !strcmp(a, "--systolic-from-target") ? &c->from_target
                            : !strcmp(a, "--systolic-annulus")     ? &c->systolic_annulus
                                                                   : NULL;
        if (slot)
            fin_cli_value(&cli, slot, " needs a value");
        else if (!strcmp(a, "--set")) {
            if (fin_cli_value(&cli, &value, " needs a value") && !fin_cli_add_set(c->sets, &c->n_sets, MAX_SETS, value))
                fin_cli_error(&cli, "too many --set options");
        } else if (!strcmp(a, "--free-edge"))
            c->free_edge = 1;
        else if (!fin_cli_standard(&cli, a))
            fin_cli_error(&cli, "unknown argument '%s' (see --help)", a);
    }
    c->help = cli.help;
    c->verbosity = cli.verbosity;
    if (!c->help && (!c->mesh || !c->output))
        fin_cli_error(&cli, "--mesh and -o are required");
    if (!c->help && (c->from_target || c->systolic_annulus) && !c->free_edge)
        fin_cli_error(&cli, "--systolic-from-target and --systolic-annulus go with --free-edge");
    return fin_cli_status(&cli);
}

/* A file from the option, else from the config key; NULL if neither. */
static int pick(const char *option, const fin_config *cfg, int from_case, const char *key, char **path)
{
    *path = NULL;
    if (option) {
        *path = fin_strdup(option);
        return *path ? FIN_OK : fin_error(FIN_ERR_MEMORY, "out of memory");
    }
    return from_case ? fin_config_file(cfg, "case", key, path) : FIN_OK;
}

/* The commissures of a free edge taken from the target are estimated (surface_boundary.h:
 * where the free edge comes nearest the annulus), and so that the map pairs the same
 * feature at both frames, the diastolic ones are estimated the same way: on the
 * diastolic free edge resampled at the systolic loop's number of points, against the
 * diastolic annulus ([case] annulus).  The given diastolic commissures @p sd are
 * replaced by the estimates (projected back onto @p dia); how far they moved is
 * reported, and warned about beyond a tenth of the mean distance between commissures. */
static int estimate_diastolic_commissures(const fin_config *cfg, const annulus_ctrl *ctrl, const fin_curve *dia,
                                          size_t m, double *sd, size_t nd, const char *pd)
{
    char *pa = NULL;
    fin_curve *annulus = NULL, *dense = NULL;
    double *est = fin_malloc(nd * sizeof *est), *pts = fin_malloc(3 * (m ? m : 1) * sizeof *pts);
    int status = est && pts ? pick(NULL, cfg, ctrl->config != NULL, "annulus", &pa)
                            : fin_error(FIN_ERR_MEMORY, "out of memory");
    if (status == FIN_OK && !pa)
        status = fin_error(FIN_ERR_USAGE, "a systolic free edge from the target needs the diastolic annulus "
                                          "([case] annulus) to place the commissures the same way at both frames");
    if (status == FIN_OK)
        status = fin_curve_read(pa, 1, "diastolic annulus", &annulus, NULL);
    double L = fin_curve_length(dia);
    for (size_t i = 0; status == FIN_OK && i < m; i++)
        fin_curve_point_at(dia, L * (double)i / (double)m, pts + 3 * i, NULL);
    if (status == FIN_OK)
        status = fin_curve_create(pts, m, 1, pd, &dense);
    if (status == FIN_OK)
        status = fin_curve_commissures_nearest_annulus(dense, annulus, nd, pd, est);
    if (status != FIN_OK)
        goto cleanup;
    double worst = 0;
    for (size_t k = 0; k < nd; k++) {
        double x[3], s = 0, off = 0;
        fin_curve_point_at(dense, est[k], x, NULL);
        fin_curve_project(dia, x, &s, &off, NULL);
        est[k] = s;
    }
    for (size_t j = 0; j < nd; j++) {
        double best = HUGE_VAL;
        for (size_t k = 0; k < nd; k++)
            best = fmin(best, fmin(fin_curve_forward_distance(dia, sd[j], est[k]),
                                   fin_curve_forward_distance(dia, est[k], sd[j])));
        worst = fmax(worst, best);
    }
    fin_info("commissures placed where the free edge comes nearest the annulus, at both frames: on %s within "
             "%.2f mm (along the curve) of the given ones", pd, worst);
    if (worst > 0.1 * L / (double)nd)
        fin_warning("the commissure estimate lands %.2f mm from a given commissure on %s: the mapped free edge "
                    "may slide by as much (give systolic_free_edge and its commissures instead)", worst, pd);
    memcpy(sd, est, nd * sizeof *sd);
cleanup:
    fin_free(pa);
    fin_free(est);
    fin_free(pts);
    fin_curve_destroy(&annulus);
    fin_curve_destroy(&dense);
    return status;
}

static int compare_double(const void *x, const void *y)
{
    double a = *(const double *)x, b = *(const double *)y;
    return a < b ? -1 : a > b;
}

static int run(const annulus_ctrl *ctrl)
{
    int status = FIN_OK;
    double start = fin_wall_seconds();
    fin_config *cfg = NULL;
    char *pd = NULL, *ps = NULL, *pc = NULL, *pcs = NULL, *psa = NULL;
    fin_curve *dia = NULL, *sys = NULL, *sys_annulus = NULL;
    fin_mesh *target = NULL;
    fin_point_pool pool = {0}, pool_s = {0};
    fin_file_list list = {0}, list_s = {0};
    double *sd = NULL, *ss = NULL, *unused = NULL, *mags = NULL;
    const char **ld = NULL, **lunused = NULL, **ls = NULL;
    size_t nd = 0, nu = 0, ns = 0;
    fin_mesh *mesh = NULL;
    const curve_role *role = ctrl->free_edge ? &FREE_EDGE_ROLE : &ANNULUS_ROLE;
    const char *what = role->what;
    char what_d[64], what_s[64];
    snprintf(what_d, sizeof what_d, "diastolic %s", what);
    snprintf(what_s, sizeof what_s, "systolic %s", what);
    FIN_TRY(fin_config_load(ctrl->config, ctrl->n_sets, ctrl->sets, &cfg));
    double tolerance = fin_config_real(cfg, "mesh", "curve_tolerance");
    FIN_TRY(pick(ctrl->diastolic, cfg, ctrl->config != NULL, role->curve, &pd));
    FIN_TRY(pick(ctrl->systolic, cfg, ctrl->config != NULL, role->systolic, &ps));
    FIN_TRY(pick(ctrl->commissures, cfg, ctrl->config != NULL, role->commissures, &pc));
    FIN_TRY(pick(ctrl->systolic_commissures, cfg, ctrl->config != NULL, role->systolic_commissures, &pcs));
    /* the systolic free edge from the target surface instead of a curve file */
    int from_target = ctrl->free_edge && (ctrl->from_target ||
                                          (ctrl->config && fin_config_bool(cfg, "case", "systolic_free_edge_from_target")));
    if (from_target) {
        fin_free(ps);
        ps = NULL;
        FIN_TRY(pick(ctrl->from_target, cfg, ctrl->config != NULL, "target", &ps));
        FIN_TRY(pick(ctrl->systolic_annulus, cfg, ctrl->config != NULL, "systolic_annulus", &psa));
        if (!psa && ctrl->config && !fin_config_bool(cfg, "loads", "annulus_motion")) /* a fixed annulus */
            FIN_TRY(pick(NULL, cfg, 1, "annulus", &psa));
        if (!ps || !psa)
            FIN_TRY(fin_error(FIN_ERR_USAGE, "a systolic free edge from the target needs the target and the "
                                             "systolic annulus (--systolic-from-target, --systolic-annulus or "
                                             "[case] target, systolic_annulus)"));
    }
    if (!pd || !ps)
        FIN_TRY(fin_error(FIN_ERR_USAGE, "need the diastolic and systolic %s curves (--diastolic, "
                                         "--systolic or [case] %s, %s)", what, role->curve, role->systolic));
    FIN_TRY(fin_curve_read(pd, 1, what_d, &dia, NULL));
    if (pc) {
        FIN_TRY(fin_file_list_add(&list, pc));
        FIN_TRY(fin_point_pool_read(&list, &pool));
        FIN_TRY(fin_point_pool_assign(&pool, dia, NULL, tolerance, &sd, &ld, &nd, &unused, &lunused, &nu));
    }
    ss = fin_malloc((nd ? nd : 1) * sizeof *ss);
    if (!ss)
        FIN_TRY(fin_error(FIN_ERR_MEMORY, "out of memory"));
    if (from_target) {
        FIN_TRY(fin_curve_read(psa, 1, "systolic annulus", &sys_annulus, NULL));
        FIN_TRY(fin_mesh_read(ps, &target));
        FIN_TRY(fin_surface_free_edge(target, sys_annulus, dia, nd, ps, &sys, ss));
        fin_info("systolic free edge from %s: its longest boundary loop besides the one nearest %s, %zu vertices, "
                 "%.3f mm", ps, psa,
                 fin_curve_control_count(sys), fin_curve_length(sys));
        if (!nd)
            FIN_TRY(fin_error(FIN_ERR_USAGE, "a systolic free edge from the target needs the free-edge commissures "
                                             "([case] free_edge_commissures): the loop has no start to map from"));
        FIN_TRY(estimate_diastolic_commissures(cfg, ctrl, dia, fin_curve_control_count(sys), sd, nd, pd));
    } else {
        /* Nodes are projected onto the diastolic curve only; the systolic one is evaluated
         * at arc lengths, and a closed valve's systolic free edge touches itself. */
        FIN_TRY(fin_curve_read_checked(ps, 1, !ctrl->free_edge, what_s, &sys, NULL));
        FIN_TRY(fin_curves_check_direction(dia, sys, ps));
    }
    if (from_target) /* both sets of estimates ascend along their curves: pair them by order */
        FIN_TRY(fin_commissures_order(dia, sd, NULL, sys, ss, NULL, nd, NULL));
    else if (nd && pcs) {
        double *u2 = NULL;
        const char **l2 = NULL;
        size_t n2 = 0;
        fin_free(ss);
        ss = NULL;
        FIN_TRY(fin_file_list_add(&list_s, pcs));
        FIN_TRY(fin_point_pool_read(&list_s, &pool_s));
        status = fin_point_pool_assign(&pool_s, sys, NULL, tolerance, &ss, &ls, &ns, &u2, &l2, &n2);
        fin_free(u2);
        fin_free(l2);
        FIN_TRY(status);
        if (ns != nd)
            FIN_TRY(fin_error(FIN_ERR_INPUT, "%s: %zu commissures, but %zu on the %s", pcs, ns, nd, what_d));
        /* match by label when both have them, else by order along the curves */
        FIN_TRY(fin_commissures_order(dia, sd, ld, sys, ss, ls, nd, NULL));
    } else if (nd) {
        for (size_t j = 0; j < nd; j++) {
            const double *p = pool.points + 3 * j;
            size_t best = 0;
            double bd = HUGE_VAL;
            for (size_t i = 0; i < fin_curve_control_count(dia); i++) {
                const double *q = fin_curve_control_point(dia, i);
                double d = sqrt((p[0] - q[0]) * (p[0] - q[0]) + (p[1] - q[1]) * (p[1] - q[1]) +
                                (p[2] - q[2]) * (p[2] - q[2]));
                if (d < bd) {
                    bd = d;
                    best = i;
                }
            }
            if (bd > tolerance)
                FIN_TRY(fin_error(FIN_ERR_INPUT,
                                  "%s: commissure %zu is %.3f mm from every diastolic control point; give "
                                  "the systolic commissures (--systolic-commissures)", pc, j + 1, bd));
            if (fin_curve_control_count(sys) != fin_curve_control_count(dia))
                FIN_TRY(fin_error(FIN_ERR_INPUT,
                                  "%s has %zu control points and %s %zu: give the systolic commissures "
                                  "(--systolic-commissures)", pd, fin_curve_control_count(dia), ps,
                                  fin_curve_control_count(sys)));
            ss[j] = fin_curve_control_arclength(sys, best);
            fin_verbose("commissure %zu: diastolic control point %zu", j + 1, best + 1);
        }
        FIN_TRY(fin_commissures_order(dia, sd, NULL, sys, ss, NULL, nd, NULL));
    }
    fin_annulus_pair pair = {dia, sys, sd, ss, nd};
    FIN_TRY(fin_annulus_pair_check(&pair, ps));
    FIN_TRY(fin_mesh_read(ctrl->mesh, &mesh));
    const fin_array *tag = fin_mesh_point_array(mesh, role->tag);
    const fin_array *on_annulus = ctrl->free_edge ? fin_mesh_point_array(mesh, "annulus") : NULL;
    if (!tag || tag->type != FIN_ARRAY_INT || (on_annulus && on_annulus->type != FIN_ARRAY_INT))
        FIN_TRY(fin_error(FIN_ERR_INPUT, "%s: no int point array \"%s\" (tag the mesh with finesse-loft)",
                          ctrl->mesh, role->tag));
    fin_array *u = NULL;
    FIN_TRY(fin_mesh_add_point_array(mesh, role->array, FIN_ARRAY_REAL, 3, &u));
    mags = fin_malloc((mesh->n_points ? mesh->n_points : 1) * sizeof *mags);
    if (!mags)
        FIN_TRY(fin_error(FIN_ERR_MEMORY, "out of memory"));
    size_t n_ann = 0;
    double max_off = 0, max_u = 0;
    for (size_t i = 0; i < mesh->n_points; i++) {
        if (!tag->ints[i] || (on_annulus && on_annulus->ints[i]))
            continue; /* (a free-edge node on the annulus follows the annulus) */
        double off = 0;
        fin_annulus_map_point(&pair, mesh->points + 3 * i, u->reals + 3 * i, &off);
        double m = sqrt(u->reals[3 * i] * u->reals[3 * i] + u->reals[3 * i + 1] * u->reals[3 * i + 1] +
                        u->reals[3 * i + 2] * u->reals[3 * i + 2]);
        if (!isfinite(m))
            FIN_TRY(fin_error(FIN_ERR_NUMERIC, "%s: node %zu: displacement is not finite", ctrl->mesh, i));
        mags[n_ann++] = m;
        if (off > max_off)
            max_off = off;
        if (m > max_u)
            max_u = m;
    }
    if (n_ann == 0)
        FIN_TRY(fin_error(FIN_ERR_INPUT, "%s: no node is tagged %s%s", ctrl->mesh, role->tag,
                          on_annulus ? " off the annulus" : ""));
    if (max_off > tolerance)
        fin_warning("%s nodes lie up to %.3f mm off the diastolic curve (tolerance %.3f mm)", what, max_off,
                    tolerance);
    qsort(mags, n_ann, sizeof *mags, compare_double);
    double median = n_ann % 2 ? mags[n_ann / 2] : 0.5 * (mags[n_ann / 2 - 1] + mags[n_ann / 2]);
    double Ld = fin_curve_length(dia), Ls = fin_curve_length(sys);
    double hd = fin_curve_height(dia), hs = fin_curve_height(sys);
    fin_info("perimeter: diastolic %.3f mm, systolic %.3f mm (%+.2f %%)", Ld, Ls, 100 * (Ls / Ld - 1));
    if (ctrl->free_edge && Ls < (1 - FREE_EDGE_SHORTENING_WARN) * Ld)
        fin_warning("%s is %.0f %% shorter than %s: the prescribed edge compresses the leaflets' free edge by "
                    "that much (a closed valve's edge folds between clicked points, and a spline through few "
                    "of them cuts across the folds: give the curve densely)", ps, 100 * (1 - Ls / Ld), pd);
    fin_info("%s height: diastolic %.3f mm, systolic %.3f mm", what, hd, hs);
    fin_info("displacement of %zu %s nodes: min %.3f, median %.3f, max %.3f mm (nodes up to %.3f mm "
             "off the diastolic curve)", n_ann, what, mags[0], median, max_u, max_off);
    char nodes_key[40];
    snprintf(nodes_key, sizeof nodes_key, "%s_nodes", role->tag);
    json_t *info = json_pack("{s:s, s:s, s:s, s:I, s:f, s:f, s:f, s:f, s:I, s:f, s:f, s:f, s:f, s:f}",
                             "program", PROGRAM, "diastolic", pd, "systolic", ps, "commissures",
                             (json_int_t)nd, "perimeter_diastolic_mm", Ld, "perimeter_systolic_mm", Ls,
                             "height_diastolic_mm", hd, "height_systolic_mm", hs, nodes_key,
                             (json_int_t)n_ann, "min_displacement_mm", mags[0],
                             "median_displacement_mm", median, "max_displacement_mm", max_u,
                             "max_off_curve_mm", max_off, "wall_time_s", fin_wall_seconds() - start);
    if (!info)
        FIN_TRY(fin_error(FIN_ERR_MEMORY, "out of memory for metadata"));
    FIN_TRY(fin_mesh_set_metadata(mesh, role->tag, info));
    FIN_TRY(fin_mesh_write(mesh, ctrl->output, FIN_SPACE_LPS));
    fin_info("wrote %s", ctrl->output);
cleanup:
    fin_free(pd);
    fin_free(ps);
    fin_free(pc);
    fin_free(pcs);
    fin_free(psa);
    fin_curve_destroy(&dia);
    fin_curve_destroy(&sys);
    fin_curve_destroy(&sys_annulus);
    fin_mesh_destroy(&target);
    fin_point_pool_clear(&pool);
    fin_point_pool_clear(&pool_s);
    fin_file_list_clear(&list);
    fin_file_list_clear(&list_s);
    fin_free(sd);
    fin_free(ss);
    fin_free(unused);
    fin_free(ld);
    fin_free(lunused);
    fin_free(ls);
    fin_free(mags);
    fin_mesh_destroy(&mesh);
    fin_config_destroy(&cfg);
    return status;
}

int main(int argc, char **argv)
{
    annulus_ctrl ctrl;
    memset(&ctrl, 0, sizeof ctrl);
    fin_log_init(PROGRAM);
    if (parse(argc, argv, &ctrl) != FIN_OK) {
        usage(stderr);
        return 2;
    }
    if (ctrl.help) {
        usage(stdout);
        return 0;
    }
    fin_log_set_verbosity(ctrl.verbosity);
    return fin_cli_exit_code(run(&ctrl));
}
