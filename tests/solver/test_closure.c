/* test_closure.c: TC2 closes (issue 6).  finesse-synth tc2 + finesse-loft +
 * finesse-forward with the case's own settings (configs/tc2.ini: chordae,
 * contact, dynamic over 55 ms with mass damping); about a minute on one core.
 *
 * Checks on the closed state, each independent of the contact kernel where it
 * can be:
 *  - the free edges moved from 4 mm off the coaptation line (open) to within
 *    1.5 mm of it (closed leaflets meet there; between chordae insertions the
 *    free edge bows away by up to ~1 mm, and each mid-surface sits h/2 =
 *    0.2 mm off the contact plane);
 *  - no node of leaflet 1 (the -y side) lies beyond leaflet 2: wherever a
 *    leaflet-2 node is within 0.5 mm of it in x and z, it has the larger y,
 *    up to 5 % of the thickness (the gap bound), and the kernel's own
 *    minimum gap is at least -5 % of h;
 *  - contact area and the coaptation length along the free edge are reported
 *    and positive;
 *  - the run ends at rest: kinetic energy below 1e-3 of the stored energy
 *    (a quasi-static end state, not a snapshot of an oscillation);
 *  - work balance (dynamics.h): the work of the pressure equals kinetic +
 *    stored (shells, chordae, contact) + damping work + what the integrator
 *    dissipated, and that last term is never negative beyond 1e-4 of the
 *    work at any step (contact does not inject energy) and below 1e-2 of it
 *    at the end (measured: 3e-10 and 6e-5).
 */
#include "log.h"
#include "mesh.h"
#include "surface_io.h"
#include "test.h"

#include <jansson.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static void test_tc2_closes(void)
{
    const char *dir = test_tmp_dir();
    char log[16384], mesh_path[512], truth[512], ini[512];
    snprintf(mesh_path, sizeof mesh_path, "%s/tc2/mesh.vtkhdf", dir);
    snprintf(truth, sizeof truth, "%s/tc2/truth.vtkhdf", dir);
    snprintf(ini, sizeof ini, "%s/tc2/case.ini", dir);
    int rc = test_run(log, sizeof log, "%s/finesse-synth tc2 -c configs/tc2.ini -o %s/tc2 -q", test_bin_dir(),
                      dir);
    TEST_CHECK(rc == 0, "finesse-synth exit %d: %s", rc, log);
    rc = test_run(log, sizeof log, "%s/finesse-loft -c %s -o %s -q", test_bin_dir(), ini, mesh_path);
    TEST_CHECK(rc == 0, "finesse-loft exit %d: %s", rc, log);
    rc = test_run(log, sizeof log, "OMP_NUM_THREADS=1 %s/finesse-forward %s -c %s -o %s -q", test_bin_dir(),
                  mesh_path, ini, truth);
    TEST_CHECK(rc == 0, "finesse-forward exit %d: %s", rc, log);
    if (rc != 0)
        return;
    fin_mesh *m = NULL;
    TEST_OK(fin_mesh_read(truth, &m));
    fin_array *u = fin_mesh_point_array(m, "displacement");
    fin_array *edge = fin_mesh_point_array(m, "free_edge");
    fin_array *leaflet = fin_mesh_cell_array(m, "leaflet");
    TEST_CHECK(u && edge && leaflet, "displacement, free_edge and leaflet arrays");
    if (!u || !edge || !leaflet) {
        fin_mesh_destroy(&m);
        return;
    }
    size_t n = m->n_points;
    double *x = fin_malloc(3 * n * sizeof *x);
    int *side = fin_calloc(n, sizeof *side);
    TEST_CHECK(x && side, "memory");
    for (size_t i = 0; i < 3 * n; i++)
        x[i] = m->points[i] + u->reals[i];
    for (size_t c = 0; c < m->n_cells; c++) {
        const int64_t *p = fin_mesh_cell_points(m, c);
        for (size_t k = 0; k < fin_mesh_cell_size(m, c); k++)
            side[p[k]] = leaflet->type == FIN_ARRAY_INT ? leaflet->ints[c] : (int)leaflet->reals[c];
    }
    double open_off = INFINITY, closed_off = 0.0;
    for (size_t i = 0; i < n; i++) {
        int on_edge = edge->type == FIN_ARRAY_INT ? edge->ints[i] != 0 : edge->reals[i] != 0.0;
        if (!on_edge)
            continue;
        open_off = fmin(open_off, fabs(m->points[3 * i + 1]));
        closed_off = fmax(closed_off, fabs(x[3 * i + 1]));
    }
    /* open: the free-edge planes 4 mm off the axis (configs/tc2.ini) */
    TEST_CLOSE(open_off, 4.0, 1e-6, 0.0, "open free edges 4 mm off the coaptation line");
    TEST_CHECK(closed_off <= 1.5, "closed free edges within 1.5 mm of the coaptation line: %.3f mm", closed_off);
    /* no pass-through: leaflet 1 (-y) stays on its side of every nearby leaflet-2 node */
    const double h = 0.39, tol = 0.05 * h;
    double worst = INFINITY;
    size_t pairs = 0;
    for (size_t a = 0; a < n; a++) {
        if (side[a] != 1)
            continue;
        for (size_t b = 0; b < n; b++) {
            if (side[b] != 2 || fabs(x[3 * b] - x[3 * a]) > 0.5 || fabs(x[3 * b + 2] - x[3 * a + 2]) > 0.5)
                continue;
            pairs++;
            worst = fmin(worst, x[3 * b + 1] - x[3 * a + 1]);
        }
    }
    TEST_CHECK(pairs > 0, "some leaflet-1 and leaflet-2 nodes face each other");
    TEST_CHECK(worst >= -tol, "leaflet 1 passes leaflet 2 by %.4f mm (bound %.4f)", -worst, tol);
    json_t *fw = json_object_get(m->metadata, "forward");
    json_t *ct = json_object_get(fw, "contact");
    double min_gap_h = json_real_value(json_object_get(ct, "min_gap_over_thickness"));
    double area = json_real_value(json_object_get(ct, "contact_area"));
    double coapt = json_real_value(json_object_get(ct, "coaptation_length"));
    TEST_CHECK(json_is_object(ct), "contact metadata");
    TEST_CHECK(min_gap_h >= -0.05, "minimum gap %.4f h (issue 6: >= -0.05 h)", min_gap_h);
    TEST_CHECK(area > 0.0 && coapt > 0.0, "contact area %.3g mm^2, coaptation length %.3g mm", area, coapt);
    json_t *hist = json_object_get(fw, "history");
    json_t *last = json_array_get(hist, json_array_size(hist) - 1);
    double ke = json_real_value(json_object_get(last, "kinetic_energy"));
    double se = json_real_value(json_object_get(last, "stored_energy"));
    TEST_CHECK(se > 0.0 && ke <= 1e-3 * se, "at rest at the end: kinetic %.3g, stored %.3g N mm", ke, se);
    json_t *bal = json_object_get(json_object_get(fw, "totals"), "energy_balance");
    TEST_CHECK(json_is_object(bal), "energy balance in the metadata");
    double work = json_real_value(json_object_get(bal, "external_work"));
    double damping = json_real_value(json_object_get(bal, "damping_work"));
    double created = json_real_value(json_object_get(bal, "relative_energy_created"));
    double lost = json_real_value(json_object_get(bal, "relative_numerical_dissipation"));
    TEST_CHECK(work > 0.0 && damping > 0.0 && damping < work, "the pressure does work %.4g N mm, damping takes %.4g",
               work, damping);
    /* created energy: measured 3e-10 of the work; the bound 1e-4 leaves room for
     * the trapezoidal error of the balance's terms (4e-4 of the work on the
     * undamped disc of test_dynamics, damped here), while a contact force that
     * pushed harder than its potential would create energy at every impact */
    TEST_CHECK(created <= 1e-4, "no energy created: at most %.2g of the work at any step (bound 1e-4)", created);
    TEST_CHECK(fabs(lost) <= 1e-2, "the balance closes: integrator term %.2g of the work (bound 1e-2)", lost);
    if (getenv("FINESSE_TEST_VERBOSE"))
        fprintf(stderr,
                "tc2 closed: free edges within %.3f mm of the line (open %.3f), smallest y2 - y1 %.4f mm over %zu "
                "facing node pairs, min gap %.4f h, contact area %.2f mm^2, coaptation %.2f mm, kinetic/stored %.2g\n",
                closed_off, open_off, worst, pairs, min_gap_h, area, coapt, ke / se);
    fin_free(x);
    fin_free(side);
    fin_mesh_destroy(&m);
}

TEST_MAIN(TEST(test_tc2_closes))
