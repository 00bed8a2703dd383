/* test_real_data.c: finesse-loft (import) and finesse-annulus on the Texas TriValve
 * 1.1 cases in ../shared/data (skipped when absent).
 */
#include "log.h"
#include "mesh.h"
#include "surface_io.h"
#include "test.h"

#include <jansson.h>
#include <math.h>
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

TEST_MAIN(TEST(test_real_data), TEST(test_real_data_diseased))
