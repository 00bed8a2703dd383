/* test_stats.c: quantiles (numpy "linear" values worked by hand) and region masks. */
#include "log.h"
#include "mesh.h"
#include "stats.h"
#include "test.h"

#include <math.h>
#include <string.h>

static void test_stats_quantiles(void)
{
    /* numpy.percentile([4, 1, 3, 2], [25, 50, 75, 95]) = 1.75, 2.5, 3.25, 3.85 */
    const double v[] = {4, 1, 3, 2};
    fin_stats s;
    TEST_OK(fin_stats_compute(v, 4, NULL, &s));
    TEST_CHECK(s.count == 4 && s.min == 1 && s.max == 4, "count/min/max");
    TEST_CLOSE(s.q25, 1.75, 1e-15, 0, "h = 0.75: 1 + 0.75 (2 - 1)");
    TEST_CLOSE(s.median, 2.5, 1e-15, 0, "h = 1.5");
    TEST_CLOSE(s.q75, 3.25, 1e-15, 0, "h = 2.25");
    TEST_CLOSE(s.p95, 3.85, 1e-15, 0, "h = 2.85");
    TEST_CLOSE(s.mean, 2.5, 1e-15, 0, "mean");
    /* selection: {4, 3} -> median 3.5; abs of negatives */
    const unsigned char sel[] = {1, 0, 1, 0};
    TEST_OK(fin_stats_compute(v, 4, sel, &s));
    TEST_CHECK(s.count == 2 && s.median == 3.5 && s.q25 == 3.25, "selected median %g q25 %g", s.median, s.q25);
    const double w[] = {-0.05, 0.01, -0.02, 0.04, 0.03};
    TEST_OK(fin_stats_compute_abs(w, 5, NULL, &s));
    TEST_CLOSE(s.median, 0.03, 1e-15, 0, "median |w| of 0.01 0.02 0.03 0.04 0.05");
    TEST_CLOSE(fin_stats_fraction_within(w, 5, NULL, 0.03), 0.6, 1e-15, 0, "3 of 5 within 0.03");
    TEST_OK(fin_stats_compute(v, 4, (const unsigned char[]){0, 0, 0, 0}, &s));
    TEST_CHECK(s.count == 0 && s.median == 0 && s.max == 0, "empty selection gives zeros");
    const double single = 7;
    TEST_OK(fin_stats_compute(&single, 1, NULL, &s));
    TEST_CHECK(s.q25 == 7 && s.p95 == 7, "one value");
    const double bad[] = {1, NAN};
    fin_log_capture(1);
    TEST_CHECK(fin_stats_compute(bad, 2, NULL, &s) == FIN_ERR_NUMERIC, "NaN rejected");
    fin_log_capture(0);
    TEST_CHECK(strstr(fin_last_error(), "value 1"), "names the index: %s", fin_last_error());
    json_t *j = fin_stats_json(&s);
    TEST_CHECK(j && json_object_get(j, "median") && json_object_get(j, "q75"), "json keys");
    json_decref(j);
}

static void test_stats_regions(void)
{
    /* strip of 3 quads: nodes 0..7 (bottom 0-3, top 4-7) */
    fin_mesh *m = NULL;
    TEST_OK(fin_mesh_create(&m));
    double xyz[24] = {0};
    for (int i = 0; i < 8; i++)
        xyz[3 * i] = i % 4, xyz[3 * i + 1] = i / 4;
    TEST_OK(fin_mesh_set_points(m, 8, xyz));
    for (int c = 0; c < 3; c++) {
        int64_t q[4] = {c, c + 1, c + 5, c + 4};
        TEST_OK(fin_mesh_add_cell(m, FIN_CELL_QUAD, 4, q));
    }
    fin_array *tag;
    TEST_OK(fin_mesh_add_cell_array(m, "leaflet", FIN_ARRAY_INT, 1, &tag));
    tag->ints[0] = 2, tag->ints[1] = 2, tag->ints[2] = 5;
    unsigned char mask[8];
    TEST_OK(fin_stats_region_nodes(m, tag, 2, FIN_REGION_ANY, mask));
    const unsigned char any[8] = {1, 1, 1, 0, 1, 1, 1, 0};
    TEST_CHECK(memcmp(mask, any, 8) == 0, "any rule");
    TEST_OK(fin_stats_region_nodes(m, tag, 2, FIN_REGION_ALL, mask));
    const unsigned char all[8] = {1, 1, 0, 0, 1, 1, 0, 0};
    TEST_CHECK(memcmp(mask, all, 8) == 0, "all rule");
    int *values;
    size_t count;
    TEST_OK(fin_stats_tag_values(tag, &values, &count));
    TEST_CHECK(count == 2 && values[0] == 2 && values[1] == 5, "distinct tags");
    fin_free(values);
    fin_mesh_destroy(&m);
}

TEST_MAIN(TEST(test_stats_quantiles), TEST(test_stats_regions))
