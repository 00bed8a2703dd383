/* test_real_data.c: finesse-loft (import) and finesse-annulus on the Texas TriValve
 * 1.1 cases in ../shared/data (skipped when absent).
 */
#include "log.h"
#include "markups.h"
#include "mesh.h"
#include "surface_io.h"
#include "test.h"

#include <jansson.h>
#include <limits.h>
#include <math.h>
#include <stdlib.h>
#include <stdio.h>
#include <string.h>

static char out[16384];

static size_t count_ones(const fin_array *a)
{
    size_t n = 0;
    for (size_t i = 0; i < a->tuples; i++)
        n += a->ints[i] != 0;
    return n;
}

/* finesse-loft --import of the case folder @p d's reference surface and curves into @p o. */
static int run_import(const char *d, const char *o)
{
    return test_run(out, sizeof out,
                    "%s/finesse-loft --import %s/reference.vtk --annulus %s/annulus_diastole.mrk.json "
                    "--free-edge %s/free_edge_diastole.mrk.json --commissures %s/commissures.mrk.json "
                    "--commissures %s/commissures_free_edge.mrk.json -o %s",
                    test_bin_dir(), d, d, d, d, d, o);
}

/* finesse-annulus on the tagged mesh @p o with the case folder @p d's curves into @p disp. */
static int run_annulus(const char *d, const char *o, const char *disp)
{
    return test_run(out, sizeof out,
                    "%s/finesse-annulus --mesh %s --diastolic %s/annulus_diastole.mrk.json --systolic "
                    "%s/annulus_systole.mrk.json --commissures %s/commissures.mrk.json -o %s",
                    test_bin_dir(), o, d, d, d, disp);
}

/* The healthy Texas TriValve case: import tags and annular displacement. */
static void test_real_data(void)
{
    const char *d = test_shared_data("texas-trivalve-1.1/healthy");
    if (!d) {
        test_skip("texas-trivalve-1.1 not present");
        return;
    }
    char o[600];
    snprintf(o, sizeof o, "%s/healthy.vtkhdf", test_tmp_dir());
    int rc = run_import(d, o);
    TEST_CHECK(rc == 0, "import exit %d: %s", rc, out);
    /* the file's own NSET-derived tags: 244 annulus and 364 free-edge nodes, all matched */
    TEST_CHECK(strstr(out, "annulus agrees with the input file's own tags at 8587 of 8587") &&
                   strstr(out, "free_edge agrees with the input file's own tags at 8587 of 8587"),
               "boundary tags: %s", out);
    fin_mesh *mesh = NULL;
    TEST_OK(fin_mesh_read(o, &mesh));
    json_t *agree = json_object_get(json_object_get(json_object_get(mesh->metadata, "loft"), "input_tag_agreement"), "leaflet");
    double same = (double)json_integer_value(json_object_get(agree, "same"));
    /* leaflets from the commissures by relative arc position: the seams run obliquely
     * from annulus to free edge, so cells next to them may go either way: >= 97 %. */
    TEST_CHECK(same >= 0.97 * 8283, "leaflet agreement %.0f of 8283", same);
    TEST_CHECK(count_ones(fin_mesh_point_array(mesh, "annulus")) == 244, "244 annulus nodes");
    fin_mesh_destroy(&mesh);
    char disp[700];
    snprintf(disp, sizeof disp, "%s/healthy_disp.vtkhdf", test_tmp_dir());
    rc = run_annulus(d, o, disp);
    TEST_CHECK(rc == 0, "annulus exit %d: %s", rc, out);
    TEST_OK(fin_mesh_read(disp, &mesh));
    json_t *info = json_object_get(mesh->metadata, "annulus");
    double median = json_real_value(json_object_get(info, "median_displacement_mm"));
    double max = json_real_value(json_object_get(info, "max_displacement_mm"));
    printf("note healthy annulus |u|: median %.3f mm (case.txt 0.917), max %.3f mm (1.580)\n", median, max);
    /* case.txt's values are the source model's material-point displacements; ours
     * spread each inter-commissure segment uniformly by arc length on both curves,
     * which moves nodes along the annulus where the ring stretched unevenly: within
     * 0.1 mm (measured 0.942 and 1.588). */
    TEST_CLOSE(median, 0.917, 0.1, 0, "arc-length map vs material-point displacement (case.txt)");
    TEST_CLOSE(max, 1.580, 0.1, 0, "arc-length map vs material-point displacement (case.txt)");
    fin_mesh_destroy(&mesh);
}

/* The healthy valve's systolic free edge read off its target (finesse-annulus --free-edge
 * --systolic-from-target): every given diastolic free-edge commissure (AS, SP, PA) is
 * carried nearer its own systolic annulus commissure (annulus control point 1, 36 or
 * 26, case.txt) than the other two; the closed valve's folded free edge has no reliable
 * vector area (the run's direction came out wrong by it before session 11's fix: AS
 * and SP swapped, each 10 mm from the other's annulus commissure).  The commissure
 * estimate lands within 1 mm of the given ones on the diastolic edge (0.45 mm measured). */
static void test_real_free_edge_from_target(void)
{
    const char *d = test_shared_data("texas-trivalve-1.1/healthy");
    if (!d) {
        test_skip("texas-trivalve-1.1 not present");
        return;
    }
    char o[600], ini[6 * PATH_MAX], disp[700], abs_d[PATH_MAX], path[PATH_MAX + 64];
    snprintf(o, sizeof o, "%s/healthy.vtkhdf", test_tmp_dir());
    int rc = run_import(d, o);
    TEST_CHECK(rc == 0, "import exit %d: %s", rc, out);
    if (!realpath(d, abs_d)) /* (the case file's names are read relative to its own folder) */
        snprintf(abs_d, sizeof abs_d, "%s", d);
    d = abs_d;
    snprintf(ini, sizeof ini,
             "[case]\nannulus = %s/annulus_diastole.mrk.json\nfree_edge = %s/free_edge_diastole.mrk.json\n"
             "free_edge_commissures = %s/commissures_free_edge.mrk.json\nsystolic_annulus = %s/annulus_systole.mrk.json\n"
             "target = %s/target.vtk\nsystolic_free_edge_from_target = yes\n", d, d, d, d, d);
    const char *case_ini = test_write_file_in(test_tmp_dir(), "case.ini", ini, strlen(ini));
    snprintf(disp, sizeof disp, "%s/healthy_free_edge.vtkhdf", test_tmp_dir());
    rc = test_run(out, sizeof out, "%s/finesse-annulus --free-edge -c %s --mesh %s -o %s", test_bin_dir(), case_ini, o,
                  disp);
    TEST_CHECK(rc == 0, "free edge from the target: exit %d: %s", rc, out);
    const char *within = strstr(out, "mm (along the curve)");
    while (within && within > out && within[-1] != 'n')
        within--;
    double moved = within ? atof(within + 1) : HUGE_VAL;
    TEST_CHECK(moved < 1.0, "commissure estimate %.3g mm from the given ones (bound 1 mm)", moved);
    fin_mesh *mesh = NULL;
    fin_markup *comm = NULL;
    snprintf(path, sizeof path, "%s/commissures_free_edge.mrk.json", d);
    TEST_OK(fin_markup_read(path, 0, &comm));
    if (rc == 0 && fin_mesh_read(disp, &mesh) == FIN_OK) {
        const fin_array *u = fin_mesh_point_array(mesh, "displacement"), *fe = fin_mesh_point_array(mesh, "free_edge");
        const size_t expect[3] = {0, 35, 25}; /* AS, SP, PA: annulus control points 1, 36, 26 */
        fin_markup *annulus = NULL;
        snprintf(path, sizeof path, "%s/annulus_systole.mrk.json", d);
        TEST_OK(fin_markup_read(path, 0, &annulus));
        for (size_t j = 0; j < comm->n_points && j < 3 && u && fe; j++) {
            size_t node = 0;
            double bd = HUGE_VAL;
            for (size_t i = 0; i < mesh->n_points; i++) {
                const double *x = mesh->points + 3 * i, *c = comm->points + 3 * j;
                double dd = (x[0] - c[0]) * (x[0] - c[0]) + (x[1] - c[1]) * (x[1] - c[1]) + (x[2] - c[2]) * (x[2] - c[2]);
                if (fe->ints[i] && dd < bd)
                    bd = dd, node = i;
            }
            double y[3];
            for (int k = 0; k < 3; k++)
                y[k] = mesh->points[3 * node + k] + u->reals[3 * node + k];
            double dist[3];
            for (int k = 0; k < 3; k++) {
                const double *a = annulus->points + 3 * expect[k];
                dist[k] = sqrt((a[0] - y[0]) * (a[0] - y[0]) + (a[1] - y[1]) * (a[1] - y[1]) +
                               (a[2] - y[2]) * (a[2] - y[2]));
            }
            TEST_CHECK(dist[j] < dist[(j + 1) % 3] && dist[j] < dist[(j + 2) % 3],
                       "commissure %s carried %.1f mm from its own annulus commissure, %.1f / %.1f from the others",
                       comm->labels[j], dist[j], dist[(j + 1) % 3], dist[(j + 2) % 3]);
        }
        fin_markup_destroy(&annulus);
        fin_mesh_destroy(&mesh);
    }
    fin_markup_destroy(&comm);
}

/* The diseased Texas TriValve case imports as well (a second, dilated geometry). */
static void test_real_data_diseased(void)
{
    const char *d = test_shared_data("texas-trivalve-1.1/diseased");
    if (!d) {
        test_skip("texas-trivalve-1.1 not present");
        return;
    }
    char o[600];
    snprintf(o, sizeof o, "%s/diseased.vtkhdf", test_tmp_dir());
    int rc = run_import(d, o);
    TEST_CHECK(rc == 0, "import exit %d: %s", rc, out);
    TEST_CHECK(strstr(out, "annulus agrees with the input file's own tags at 10883 of 10883") &&
                   strstr(out, "free_edge agrees with the input file's own tags at 10883 of 10883"),
               "boundary tags: %s", out);
    char disp[700];
    snprintf(disp, sizeof disp, "%s/diseased_disp.vtkhdf", test_tmp_dir());
    rc = run_annulus(d, o, disp);
    TEST_CHECK(rc == 0, "annulus exit %d: %s", rc, out);
    fin_mesh *mesh = NULL;
    TEST_OK(fin_mesh_read(disp, &mesh));
    json_t *info = json_object_get(mesh->metadata, "annulus");
    double median = json_real_value(json_object_get(info, "median_displacement_mm"));
    double max = json_real_value(json_object_get(info, "max_displacement_mm"));
    double off = json_real_value(json_object_get(info, "max_off_curve_mm"));
    printf("note diseased annulus |u|: median %.3f mm, max %.3f mm (case.txt: annulus held fixed, 0)\n", median, max);
    /* The source holds this annulus fixed; the systolic curve is the same ring re-sampled,
     * so all that is left is each node's distance from the diastolic spline (the map
     * puts it onto the systolic curve): |u| <= that distance + 0.01 mm. */
    TEST_CHECK(max <= off + 0.01 && median < 0.01, "fixed annulus: max %.3f (nodes off the curve by %.3f)", max, off);
    fin_mesh_destroy(&mesh);
}

TEST_MAIN(TEST(test_real_data), TEST(test_real_free_edge_from_target), TEST(test_real_data_diseased))
