/* test_forward.c: the finesse-forward stage end to end, and the loads set up
 * from region tags (CEF distribution).
 */
#include "loads.h"
#include "log.h"
#include "model.h"
#include "surface_io.h"
#include "test.h"

#include "mesh_gen.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static void write_text(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    if (f) {
        fputs(text, f);
        fclose(f);
    }
}

static const char *disc_case =
    "[material]\n"
    "model = neo-hookean\n"
    "youngs_modulus = 1 MPa\n"
    "poisson_ratio = 0.49\n"
    "thickness = 0.39 mm\n"
    "shell_nodes = ventricular\n"
    "[loads]\n"
    "pressure = 13.3 kPa\n"
    "[solver]\n"
    "analysis = static\n";

static int write_disc(const char *dir, char *mesh_path, size_t size)
{
    fin_mesh *mesh = NULL;
    /* normal -z (toward the "atrium" below): ventricular pressure pushes down */
    int status = test_mesh_disc(12.0, 8, 5, 1, &mesh);
    if (status)
        return status;
    snprintf(mesh_path, size, "%s/mesh.vtkhdf", dir);
    status = fin_mesh_write(mesh, mesh_path, FIN_SPACE_LPS);
    fin_mesh_destroy(&mesh);
    return status;
}

static void test_forward_disc_end_to_end(void)
{
    const char *dir = test_tmp_dir();
    char mesh_path[512], ini[512], out[512], log[8192];
    TEST_OK(write_disc(dir, mesh_path, sizeof mesh_path));
    snprintf(ini, sizeof ini, "%s/case.ini", dir);
    snprintf(out, sizeof out, "%s/forward.vtkhdf", dir);
    write_text(ini, disc_case);
    int rc = test_run(log, sizeof log, "%s/finesse-forward %s -c %s -o %s -q", test_bin_dir(),
                      mesh_path, ini, out);
    TEST_CHECK(rc == 0, "finesse-forward exit %d: %s", rc, log);
    fin_mesh *result = NULL;
    TEST_OK(fin_mesh_read(out, &result));
    fin_array *u = fin_mesh_point_array(result, "displacement");
    fin_array *d = fin_mesh_point_array(result, "director");
    fin_array *ts = fin_mesh_point_array(result, "thickness_stretch");
    fin_array *e1 = fin_mesh_cell_array(result, "E1");
    fin_array *e1n = fin_mesh_point_array(result, "E1");
    fin_array *alpha = fin_mesh_cell_array(result, "eas_alpha");
    TEST_CHECK(u && d && ts && e1 && e1n && alpha, "missing output arrays");
    size_t centre = 4 * 9 + 4;
    /* Same mesh as test_benchmarks' fast disc check: within 3 % of FEBio's -7.272 mm. */
    TEST_CLOSE(u->reals[3 * centre + 2], -7.272, 0.0, 0.03, "224-quad disc apex (see test_benchmarks)");
    /* Membrane strain at the apex of an inflated disc: positive, equibiaxial-ish. */
    TEST_CHECK(e1n->reals[centre] > 0.0 && e1n->reals[centre] < 1.0, "apex E1 %g", e1n->reals[centre]);
    /* Thickness thins under biaxial stretch (nearly incompressible). */
    TEST_CHECK(ts->reals[centre] < 1.0 && ts->reals[centre] > 0.5, "apex thickness stretch %g",
               ts->reals[centre]);
    json_t *fw = json_object_get(result->metadata, "forward");
    TEST_CHECK(fw != NULL, "no forward metadata");
    json_t *hist = json_object_get(fw, "history"), *tot = json_object_get(fw, "totals");
    TEST_CHECK(json_is_array(hist) && json_array_size(hist) >= 1, "no convergence history");
    TEST_CHECK(json_integer_value(json_object_get(tot, "factorizations")) > 0, "no factorizations");
    TEST_CHECK(json_object_get(fw, "settings") != NULL, "settings not recorded");
    /* issue 6: a case without contact builds and writes nothing of it */
    TEST_CHECK(!json_object_get(fw, "contact") && !fin_mesh_point_array(result, "contact_gap") &&
                   !json_object_get(tot, "time_contact_search"),
               "contact output without [contact] enabled");
    fin_mesh_destroy(&result);
}

/* [contact] enabled: refused for nodes on a face; on the mid-surface the open
 * disc has no contact, and the outputs are there. */
static void test_forward_contact_outputs(void)
{
    const char *dir = test_tmp_dir();
    char mesh_path[512], ini[512], out[512], log[8192];
    TEST_OK(write_disc(dir, mesh_path, sizeof mesh_path));
    snprintf(ini, sizeof ini, "%s/case.ini", dir);
    snprintf(out, sizeof out, "%s/forward.vtkhdf", dir);
    write_text(ini, disc_case);
    int rc = test_run(log, sizeof log, "%s/finesse-forward %s -c %s -o %s -q --set contact.enabled=yes",
                      test_bin_dir(), mesh_path, ini, out);
    TEST_CHECK(rc == 1 && strstr(log, "shell_nodes = mid-surface"),
               "contact with nodes on a face: exit %d: %s", rc, log);
    TEST_CHECK(!test_file_exists(out), "output written on failure");
    rc = test_run(log, sizeof log,
                  "%s/finesse-forward %s -c %s -o %s -q --set contact.enabled=yes "
                  "--set material.shell_nodes=mid-surface",
                  test_bin_dir(), mesh_path, ini, out);
    TEST_CHECK(rc == 0, "finesse-forward exit %d: %s", rc, log);
    fin_mesh *result = NULL;
    TEST_OK(fin_mesh_read(out, &result));
    fin_array *gap = fin_mesh_point_array(result, "contact_gap");
    fin_array *pr = fin_mesh_point_array(result, "contact_pressure");
    TEST_CHECK(gap && pr, "no contact arrays");
    json_t *fw = json_object_get(result->metadata, "forward");
    json_t *ct = json_object_get(fw, "contact"), *tot = json_object_get(fw, "totals");
    TEST_CHECK(json_is_object(ct) && json_object_get(tot, "time_contact_search"), "no contact metadata");
    TEST_CHECK(json_real_value(json_object_get(ct, "contact_area")) == 0.0 &&
                   json_real_value(json_object_get(ct, "coaptation_length")) == 0.0,
               "an inflated disc touches nothing");
    for (size_t a = 0; a < result->n_points; a++)
        TEST_CHECK(pr->reals[a] == 0.0 && gap->reals[a] > 0.0, "node %zu: gap %g pressure %g", a,
                   gap->reals[a], pr->reals[a]);
    fin_mesh_destroy(&result);
}

static void test_forward_usage_and_failures(void)
{
    const char *dir = test_tmp_dir();
    char mesh_path[512], ini[512], out[512], log[8192];
    int rc = test_run(log, sizeof log, "%s/finesse-forward -h", test_bin_dir());
    TEST_CHECK(rc == 0 && strstr(log, "usage"), "-h: exit %d: %s", rc, log);
    rc = test_run(log, sizeof log, "%s/finesse-forward", test_bin_dir());
    TEST_CHECK(rc == 2, "no arguments: exit %d (2 expected)", rc);
    TEST_OK(write_disc(dir, mesh_path, sizeof mesh_path));
    snprintf(ini, sizeof ini, "%s/case.ini", dir);
    snprintf(out, sizeof out, "%s/forward.vtkhdf", dir);
    write_text(ini, "[material]\nthicknes = 0.39 mm\n");
    rc = test_run(log, sizeof log, "%s/finesse-forward %s -c %s -o %s", test_bin_dir(), mesh_path,
                  ini, out);
    TEST_CHECK(rc != 0 && strstr(log, "thicknes"), "bad key: exit %d: %s", rc, log);
    TEST_CHECK(!test_file_exists(out), "output written despite a bad config");
    /* No equilibrium above the membrane's limit pressure: clean failure, exit 1,
     * no output, a message naming the step, time and element. */
    write_text(ini, disc_case);
    rc = test_run(log, sizeof log,
                  "%s/finesse-forward %s -c %s -o %s -q --set loads.pressure=2MPa "
                  "--set solver.static_min_step=1e-3 --set solver.max_iterations=12",
                  test_bin_dir(), mesh_path, ini, out);
    TEST_CHECK(rc == 1, "impossible load: exit %d (1 expected): %s", rc, log);
    TEST_CHECK(strstr(log, "step") && strstr(log, "time") && strstr(log, "element"),
               "failure message: %s", log);
    TEST_CHECK(!test_file_exists(out), "output written despite the failure");
}

static void test_cef_distribution(void)
{
    /* Strip 4 x 1 (4 x 1 quads): annulus on y = 0, x = 0, x = 4; free edge y = 1.
     * Annulus plane z = 0, cell normals +z, so the CEF points to -z; the free-edge
     * nodes at x = 0, 4 carry half the share of the three inner ones. */
    fin_mesh *mesh = NULL;
    fin_model *model = NULL;
    TEST_OK(test_mesh_strip(4.0, 1.0, 4, 1, &mesh));
    fin_array *an = NULL, *fe = NULL;
    TEST_OK(fin_mesh_add_point_array(mesh, "annulus", FIN_ARRAY_INT, 1, &an));
    TEST_OK(fin_mesh_add_point_array(mesh, "free_edge", FIN_ARRAY_INT, 1, &fe));
    for (size_t a = 0; a < mesh->n_points; a++) {
        double x = mesh->points[3 * a], y = mesh->points[3 * a + 1];
        an->ints[a] = y < 1e-12 || x < 1e-12 || x > 4 - 1e-12;
        fe->ints[a] = y > 1 - 1e-12;
    }
    mesh->points[3 * 1 + 2] = 0.0;
    TEST_OK(fin_model_create(mesh, &model));
    double dir[3], length;
    TEST_OK(fin_loads_cef(model, mesh, 6.0, dir, &length));
    TEST_CLOSE(length, 4.0, 1e-12, 0.0, "free-edge length of the strip");
    TEST_CLOSE(dir[2], -1.0, 1e-12, 0.0, "annulus plane normal toward the ventricle (-z)");
    double total = 0.0;
    for (size_t a = 0; a < mesh->n_points; a++) {
        total += model->force[6 * a + 2];
        double x = mesh->points[3 * a];
        if (fe->ints[a]) {
            double share = (x < 1e-12 || x > 4 - 1e-12) ? 0.5 / 4.0 : 1.0 / 4.0;
            TEST_CLOSE(model->force[6 * a + 2], -6.0 * share, 1e-12, 0.0, "length share");
        } else
            TEST_CLOSE(model->force[6 * a + 2], 0.0, 1e-15, 0.0, "no CEF off the free edge");
    }
    TEST_CLOSE(total, -6.0, 1e-12, 0.0, "total CEF");
    fin_model_destroy(&model);
    fin_mesh_destroy(&mesh);
}

/*
 * Chordal fan ([chordae] insertion_branches): strip 4 x 1 (4 x 1 quads), free edge
 * y = 1, one chord inserting at (2.1, 1, 0) to a tip at (2, 1, -10), rest length 9.
 * One branch: one spring on node (2, 1), force law as given.  Three branches: the
 * three nearest free-edge nodes (2, 1), (3, 1), (1, 1), each with a third of the
 * force, rest lengths 9 + (|X_j - tip| - 10) (exact: sqrt(101) - 10 for the two
 * outer ones).  With the strip moved 0.3 mm down (stretch 1.0778 in the middle,
 * 1.0775 outside: the linear part of the law) the three branches' z forces add up
 * to the single chord's within 1 % (the outer branches' stretch differs in the
 * fourth digit, ~0.45 % of force, and their direction by cos = 0.9947).
 */
static void test_chordal_fan(void)
{
    const char *dir = test_tmp_dir();
    char path[512];
    snprintf(path, sizeof path, "%s/fan_chordae.json", dir);
    write_text(path, "{\"format\": \"finesse-chordae\", \"version\": 1, \"units\": \"mm\",\n"
                     " \"papillary_tips\": [{\"label\": \"P\", \"position\": [2, 1, -10]}],\n"
                     " \"chordae\": [{\"insertion\": [2.1, 1, 0], \"tip\": 0, \"rest_length\": 9}]}\n");
    fin_mesh *mesh = NULL;
    TEST_OK(test_mesh_strip(4.0, 1.0, 4, 1, &mesh));
    fin_array *fe = NULL;
    TEST_OK(fin_mesh_add_point_array(mesh, "free_edge", FIN_ARRAY_INT, 1, &fe));
    for (size_t a = 0; a < mesh->n_points; a++)
        fe->ints[a] = mesh->points[3 * a + 1] > 1 - 1e-12;
    fin_spring_law law = {2.0, 1.01, 1.03};
    double single_force = 0.0, fan_force = 0.0;
    for (int branches = 1; branches <= 3; branches += 2) {
        fin_model *model = NULL;
        size_t count = 0;
        TEST_OK(fin_model_create(mesh, &model));
        TEST_OK(fin_loads_chordae(model, mesh, path, &law, branches, &count));
        TEST_CHECK(count == 1 && model->n_springs == (size_t)branches, "%d branch(es): %zu chords, %zu springs",
                   branches, count, model->n_springs);
        double total = 0.0;
        for (size_t k = 0; k < model->n_springs; k++) {
            const fin_model_spring *sp = &model->springs[k];
            const double *X = mesh->points + 3 * sp->node;
            TEST_CHECK(fabs(X[1] - 1.0) < 1e-12 && fabs(X[0] - 2.1) < 1.5, "spring %zu on free-edge node %lld",
                       k, (long long)sp->node);
            /* exact: the rest length shifts by the node's extra distance to the tip */
            double extra = sqrt((X[0] - 2) * (X[0] - 2) + 100.0) - 10.0;
            TEST_CLOSE(sp->rest_length, 9.0 + extra, 1e-12, 0.0, "branch rest length");
            TEST_CLOSE(sp->law.force_taut, 2.0 / branches, 1e-15, 0.0, "branch force");
            double x[3] = {X[0], X[1], X[2] - 0.3}, f[3], K[9];
            fin_spring_evaluate(&sp->law, sp->rest_length, x, sp->anchor, f, K);
            total += -f[2];
        }
        if (branches == 1)
            single_force = total;
        else
            fan_force = total;
        fin_model_destroy(&model);
    }
    /* the fan carries the single chord's force (1 %: see above) */
    TEST_CHECK(single_force > 0.0, "the chord is taut: %.4g N", single_force);
    TEST_CLOSE(fan_force, single_force, 0.0, 0.01, "fan force = single chord force");
    fin_mesh_destroy(&mesh);
}

static void test_forward_prescribed_annulus(void)
{
    /* Rim moved radially outward by 5 % (from a file, ramped), no pressure:
     * the flat disc stretches homogeneously, u = 0.05 X at every node (the
     * linear field is in the element space). */
    const char *dir = test_tmp_dir();
    char mesh_path[512], disp[512], ini[512], out[512], log[8192];
    TEST_OK(write_disc(dir, mesh_path, sizeof mesh_path));
    fin_mesh *mesh = NULL, *result = NULL;
    TEST_OK(fin_mesh_read(mesh_path, &mesh));
    fin_array *u = NULL;
    TEST_OK(fin_mesh_add_point_array(mesh, "displacement", FIN_ARRAY_REAL, 3, &u));
    for (size_t a = 0; a < mesh->n_points; a++)
        for (int k = 0; k < 3; k++)
            u->reals[3 * a + k] = 0.05 * mesh->points[3 * a + k];
    snprintf(disp, sizeof disp, "%s/annulus_disp.vtkhdf", dir);
    TEST_OK(fin_mesh_write(mesh, disp, FIN_SPACE_LPS));
    snprintf(ini, sizeof ini, "%s/case.ini", dir);
    snprintf(out, sizeof out, "%s/forward.vtkhdf", dir);
    write_text(ini, "[material]\nmodel = neo-hookean\n[loads]\npressure = 0 kPa\nannulus_motion = yes\n"
                    "[solver]\nanalysis = static\n");
    int rc = test_run(log, sizeof log, "%s/finesse-forward %s -c %s -o %s --annulus %s -q",
                      test_bin_dir(), mesh_path, ini, out, disp);
    TEST_CHECK(rc == 0, "finesse-forward exit %d: %s", rc, log);
    TEST_OK(fin_mesh_read(out, &result));
    fin_array *ru = fin_mesh_point_array(result, "displacement");
    TEST_CHECK(ru != NULL, "no displacement");
    double err = 0.0;
    for (size_t a = 0; a < result->n_points; a++)
        for (int k = 0; k < 3; k++)
            err = fmax(err, fabs(ru->reals[3 * a + k] - 0.05 * result->points[3 * a + k]));
    /* Newton to its tolerances on a homogeneous state: far below 1e-6 mm. */
    TEST_CHECK(err <= 1e-6, "homogeneous stretch from the prescribed rim: max error %.3g mm", err);
    fin_mesh_destroy(&mesh);
    fin_mesh_destroy(&result);
}


/* [solver] analysis = dynamic through the stage: a damped dynamic run of the
 * same disc ends on the static apex (its own static run, relative 1e-3: the
 * damping leaves e^-(rayleigh_alpha (end_time - ramp_time)) = e^-20 of the
 * motion), records analysis_run = dynamic and per-step energies, and refuses
 * rayleigh_beta > 0 with a message naming it. */
static void test_forward_dynamic_stage(void)
{
    const char *dir = test_tmp_dir();
    char mesh_path[512], ini[512], out_s[512], out_d[512], log[8192];
    TEST_OK(write_disc(dir, mesh_path, sizeof mesh_path));
    snprintf(ini, sizeof ini, "%s/case.ini", dir);
    snprintf(out_s, sizeof out_s, "%s/static.vtkhdf", dir);
    snprintf(out_d, sizeof out_d, "%s/dynamic.vtkhdf", dir);
    write_text(ini, disc_case);
    int rc = test_run(log, sizeof log, "%s/finesse-forward %s -c %s -o %s -q", test_bin_dir(), mesh_path, ini, out_s);
    TEST_CHECK(rc == 0, "static run exit %d: %s", rc, log);
    rc = test_run(log, sizeof log,
                  "%s/finesse-forward %s -c %s -o %s -q --set solver.analysis=dynamic --set loads.ramp_time=10ms "
                  "--set solver.end_time=30ms --set solver.dt_max=1ms --set solver.dt_initial=0.5ms "
                  "--set 'solver.rayleigh_alpha=1000 1/s'",
                  test_bin_dir(), mesh_path, ini, out_d);
    TEST_CHECK(rc == 0, "dynamic run exit %d: %s", rc, log);
    fin_mesh *a = NULL, *b = NULL;
    TEST_OK(fin_mesh_read(out_s, &a));
    TEST_OK(fin_mesh_read(out_d, &b));
    size_t centre = 4 * 9 + 4;
    double ws = fin_mesh_point_array(a, "displacement")->reals[3 * centre + 2];
    double wd = fin_mesh_point_array(b, "displacement")->reals[3 * centre + 2];
    TEST_CLOSE(wd, ws, 0, 1e-3, "damped dynamic apex = static apex");
    json_t *fw = json_object_get(b->metadata, "forward");
    TEST_CHECK(!strcmp(json_string_value(json_object_get(fw, "analysis_run")), "dynamic"), "analysis_run");
    json_t *hist = json_object_get(fw, "history");
    json_t *last = json_array_get(hist, json_array_size(hist) - 1);
    TEST_CHECK(json_object_get(last, "kinetic_energy") && json_object_get(last, "stored_energy"),
               "dynamic history has the energies");
    TEST_CLOSE(json_real_value(json_object_get(last, "time")), 0.03, 1e-12, 0, "ends at end_time (s)");
    fin_mesh_destroy(&a);
    fin_mesh_destroy(&b);
    TEST_RUN_EXPECT(log, sizeof log, 2, "rayleigh_beta", "%s/finesse-forward %s -c %s -o %s/x.vtkhdf -q --set solver.analysis=dynamic "
                    "--set solver.rayleigh_beta=1ms", test_bin_dir(), mesh_path, ini, dir);
}

/* [loads] prescribed_free_edge with --free-edge: the nodes tagged free_edge
 * (here the inner ring of the disc, r < 3 mm) follow the file's displacement
 * (1 mm down) exactly, the rest of the disc (rim pinned, no pressure) follows
 * between 0 and 1 mm; a missing file and a mesh with other points are refused
 * with messages naming them, and nothing is written. */
static void test_forward_prescribed_free_edge(void)
{
    const char *dir = test_tmp_dir();
    char mesh_path[512], disp[512], bad[512], ini[512], out[512], log[8192];
    fin_mesh *mesh = NULL, *result = NULL, *other = NULL;
    TEST_OK(test_mesh_disc(12.0, 8, 5, 1, &mesh));
    fin_array *tag = NULL, *u = NULL;
    TEST_OK(fin_mesh_add_point_array(mesh, "free_edge", FIN_ARRAY_INT, 1, &tag));
    size_t tagged = 0;
    for (size_t a = 0; a < mesh->n_points; a++) {
        tag->ints[a] = hypot(mesh->points[3 * a], mesh->points[3 * a + 1]) < 3.0;
        tagged += (size_t)tag->ints[a];
    }
    TEST_CHECK(tagged >= 4, "inner ring tagged (%zu nodes)", tagged);
    snprintf(mesh_path, sizeof mesh_path, "%s/mesh.vtkhdf", dir);
    TEST_OK(fin_mesh_write(mesh, mesh_path, FIN_SPACE_LPS));
    TEST_OK(fin_mesh_add_point_array(mesh, "displacement", FIN_ARRAY_REAL, 3, &u));
    for (size_t a = 0; a < mesh->n_points; a++)
        u->reals[3 * a + 2] = -1.0;
    snprintf(disp, sizeof disp, "%s/truth.vtkhdf", dir);
    TEST_OK(fin_mesh_write(mesh, disp, FIN_SPACE_LPS));
    TEST_OK(test_mesh_disc(12.0, 4, 3, 1, &other));
    fin_array *uo = NULL;
    TEST_OK(fin_mesh_add_point_array(other, "displacement", FIN_ARRAY_REAL, 3, &uo));
    snprintf(bad, sizeof bad, "%s/other.vtkhdf", dir);
    TEST_OK(fin_mesh_write(other, bad, FIN_SPACE_LPS));
    snprintf(ini, sizeof ini, "%s/case.ini", dir);
    snprintf(out, sizeof out, "%s/forward.vtkhdf", dir);
    write_text(ini, "[material]\nmodel = neo-hookean\n[loads]\npressure = 0 kPa\nprescribed_free_edge = yes\n"
                    "[solver]\nanalysis = static\n");
    int rc = test_run(log, sizeof log, "%s/finesse-forward %s -c %s -o %s --free-edge %s -q", test_bin_dir(),
                      mesh_path, ini, out, disp);
    TEST_CHECK(rc == 0, "finesse-forward exit %d: %s", rc, log);
    TEST_OK(fin_mesh_read(out, &result));
    fin_array *ru = fin_mesh_point_array(result, "displacement");
    double worst = 0.0;
    int between = 1;
    for (size_t a = 0; a < result->n_points; a++) {
        double w = ru->reals[3 * a + 2];
        if (tag->ints[a])
            worst = fmax(worst, fabs(w + 1.0));
        else
            between &= w <= 1e-12 && w >= -1.0 - 1e-12;
    }
    TEST_CLOSE(worst, 0.0, 1e-12, 0, "free-edge nodes exactly at the prescribed displacement (constrained dofs)");
    TEST_CHECK(between, "the other nodes between the pinned rim and the prescribed ring");
    char missing[600];
    snprintf(missing, sizeof missing, "%s/missing.vtkhdf", dir);
    TEST_RUN_EXPECT(log, sizeof log, 2, "--free-edge", "%s/finesse-forward %s -c %s -o %s -q", test_bin_dir(),
                    mesh_path, ini, missing);
    TEST_RUN_EXPECT(log, sizeof log, 1, "other.vtkhdf", "%s/finesse-forward %s -c %s -o %s --free-edge %s -q",
                    test_bin_dir(), mesh_path, ini, missing, bad);
    TEST_CHECK(access(missing, F_OK) != 0, "no output after a refused run");
    fin_mesh_destroy(&mesh);
    fin_mesh_destroy(&other);
    fin_mesh_destroy(&result);
}

/* Flat start of a thin membrane (issue 5, stability): the 12 mm disc at
 * h = 0.05 mm (R/h = 240, Lee-Sacks defaults, 13.3 kPa) converges through the
 * stage with its default update cap ([solver] max_increment 1 mm; without it
 * the first update overshoots and step 1 fails: docs/readme/forward.md), and
 * the cap only changes the path: a 0.5 mm cap ends at the same apex (relative
 * 1e-4, the Newton tolerances). */
static void test_forward_thin_flat_start(void)
{
    const char *dir = test_tmp_dir();
    char mesh_path[512], ini[512], out1[512], out2[512], log[8192];
    TEST_OK(write_disc(dir, mesh_path, sizeof mesh_path));
    snprintf(ini, sizeof ini, "%s/case.ini", dir);
    snprintf(out1, sizeof out1, "%s/cap1.vtkhdf", dir);
    snprintf(out2, sizeof out2, "%s/cap05.vtkhdf", dir);
    write_text(ini, "[material]\nthickness = 0.05 mm\n[loads]\npressure = 13.3 kPa\n[solver]\nanalysis = static\n");
    int rc = test_run(log, sizeof log, "%s/finesse-forward %s -c %s -o %s -q", test_bin_dir(), mesh_path, ini, out1);
    TEST_CHECK(rc == 0, "thin flat start with the default cap: exit %d: %s", rc, log);
    rc = test_run(log, sizeof log, "%s/finesse-forward %s -c %s -o %s -q --set 'solver.max_increment=0.5 mm'",
                  test_bin_dir(), mesh_path, ini, out2);
    TEST_CHECK(rc == 0, "thin flat start with a 0.5 mm cap: exit %d: %s", rc, log);
    fin_mesh *a = NULL, *b = NULL;
    TEST_OK(fin_mesh_read(out1, &a));
    TEST_OK(fin_mesh_read(out2, &b));
    size_t centre = 4 * 9 + 4;
    double w1 = fin_mesh_point_array(a, "displacement")->reals[3 * centre + 2];
    double w2 = fin_mesh_point_array(b, "displacement")->reals[3 * centre + 2];
    TEST_CHECK(w1 < -1.0 && isfinite(w1), "the thin disc inflates downward (apex %g mm)", w1);
    TEST_CLOSE(w2, w1, 0, 1e-4, "the cap changes the path, not the equilibrium");
    fin_mesh_destroy(&a);
    fin_mesh_destroy(&b);
}

TEST_MAIN(TEST(test_chordal_fan), TEST(test_forward_thin_flat_start), TEST(test_forward_prescribed_free_edge), TEST(test_forward_dynamic_stage), TEST(test_forward_prescribed_annulus), TEST(test_forward_disc_end_to_end), TEST(test_forward_contact_outputs), TEST(test_forward_usage_and_failures),
          TEST(test_cef_distribution))
