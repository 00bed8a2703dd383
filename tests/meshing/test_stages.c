/* test_stages.c: finesse-synth, finesse-loft, finesse-annulus and finesse-target
 * end to end through their files, bad inputs, and the real Texas TriValve data.
 */
#include "bvh.h"
#include "geom.h"
#include "log.h"
#include "markups.h"
#include "mesh.h"
#include "quality.h"
#include "surface_io.h"
#include "test.h"

#include <jansson.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

static char out[16384];

static int synth_and_loft(int tc, const char *dir, const char *extra)
{
    int rc = test_run(out, sizeof out, "%s/finesse-synth tc%d -o %s -q", test_bin_dir(), tc, dir);
    if (rc != 0)
        return rc;
    return test_run(out, sizeof out, "%s/finesse-loft -c %s/case.ini -o %s/mesh.vtkhdf %s", test_bin_dir(), dir,
                    dir, extra ? extra : "");
}

static size_t count_ones(const fin_array *a)
{
    size_t n = 0;
    for (size_t i = 0; i < a->tuples; i++)
        n += a->ints[i] != 0;
    return n;
}

/* All three cases: synth + loft write a valid tagged mesh with its quality in the metadata. */
static void test_cases_end_to_end(void)
{
    const size_t expect_leaflets[4] = {0, 1, 2, 2};
    const char *tmp = test_tmp_dir(); /* a fresh folder per call */
    for (int tc = 1; tc <= 3; tc++) {
        char dir[600], path[700];
        snprintf(dir, sizeof dir, "%s/tc%d", tmp, tc);
        int rc = synth_and_loft(tc, dir, NULL);
        TEST_CHECK(rc == 0, "tc%d: exit %d: %s", tc, rc, out);
        TEST_CHECK(strstr(out, "min scaled Jacobian") != NULL, "quality report on stdout: %s", out);
        snprintf(path, sizeof path, "%s/mesh.vtkhdf", dir);
        fin_mesh *mesh = NULL;
        TEST_OK(fin_mesh_read(path, &mesh));
        const char *cells[] = {"leaflet", "commissure", "coaptation", "belly"};
        for (int k = 0; k < 4; k++)
            TEST_CHECK(fin_mesh_cell_array(mesh, cells[k]) != NULL, "tc%d: cell array %s", tc, cells[k]);
        TEST_CHECK(fin_mesh_point_array(mesh, "annulus") && fin_mesh_point_array(mesh, "free_edge"),
                   "tc%d: point arrays", tc);
        TEST_CHECK(fin_mesh_node_set(mesh, "annulus") != NULL, "tc%d: node set annulus", tc);
        int max_leaflet = 0;
        const fin_array *leaf = fin_mesh_cell_array(mesh, "leaflet");
        for (size_t c = 0; c < mesh->n_cells; c++)
            if (leaf->ints[c] > max_leaflet)
                max_leaflet = leaf->ints[c];
        TEST_CHECK((size_t)max_leaflet == expect_leaflets[tc], "tc%d: %d leaflets", tc, max_leaflet);
        json_t *q = json_object_get(json_object_get(mesh->metadata, "loft"), "quality");
        TEST_CHECK(q && json_real_value(json_object_get(q, "min_scaled_jacobian")) > 0.5,
                   "tc%d: quality in metadata", tc);
        TEST_CHECK(json_object_get(mesh->metadata, "settings") != NULL, "tc%d: settings in metadata", tc);
        if (tc == 1)
            TEST_CHECK(count_ones(fin_mesh_point_array(mesh, "free_edge")) == 0, "tc1 has no free edge");
        if (tc == 3)
            TEST_CHECK(count_ones(fin_mesh_cell_array(mesh, "commissure")) > 0, "tc3 commissure region");
        fin_mesh_destroy(&mesh);
    }
    /* the chordae file of tc3 */
    char path[700];
    snprintf(path, sizeof path, "%s/tc3/chordae.json", tmp);
    json_error_t err;
    json_t *ch = json_load_file(path, 0, &err);
    TEST_CHECK(ch && json_array_size(json_object_get(ch, "chordae")) == 24 &&
                   json_array_size(json_object_get(ch, "papillary_tips")) == 2,
               "chordae.json: %s", err.text);
    json_decref(ch);
}

/* Write a curve markup file by hand (any number of points, any type). */
static void write_curve_json(const char *path, const char *type, const double *p, size_t n)
{
    FILE *f = fopen(path, "w");
    fprintf(f, "{\"markups\": [{\"type\": \"%s\", \"coordinateSystem\": \"LPS\", \"controlPoints\": [", type);
    for (size_t i = 0; i < n; i++)
        fprintf(f, "%s{\"label\": \"P%zu\", \"position\": [%.17g, %.17g, %.17g], \"positionStatus\": \"defined\"}",
                i ? ", " : "", i + 1, p[3 * i], p[3 * i + 1], p[3 * i + 2]);
    fprintf(f, "]}]}\n");
    fclose(f);
}

static void circle(double r, double z, size_t n, int reverse, double *p)
{
    for (size_t i = 0; i < n; i++) {
        double phi = 2 * M_PI * (double)i / (double)n * (reverse ? -1 : 1);
        p[3 * i] = r * cos(phi), p[3 * i + 1] = r * sin(phi), p[3 * i + 2] = z;
    }
}

/* Each bad input: exit 1, one clear message, no output file. */
static void test_loft_bad_inputs(void)
{
    const char *d = test_tmp_dir();
    char a[600], f[600], c[600], o[600];
    double p[3 * 40], q[3 * 40];
    snprintf(a, sizeof a, "%s/annulus.mrk.json", d);
    snprintf(f, sizeof f, "%s/free_edge.mrk.json", d);
    snprintf(c, sizeof c, "%s/commissures.mrk.json", d);
    snprintf(o, sizeof o, "%s/mesh.vtkhdf", d);
    struct {
        const char *what, *expect;
    } cases[5] = {{"open curve for a disc", "is an open Curve"},
                  {"two points", "at least 3"},
                  {"figure eight", "crosses itself"},
                  {"commissure off its curve", "from the nearer curve"},
                  {"opposite directions", "opposite directions"}};
    for (int k = 0; k < 5; k++) {
        char extra[1400] = "";
        circle(10, 0, 32, 0, p);
        circle(6, -8, 32, k == 4, q);
        if (k == 0)
            write_curve_json(a, "Curve", p, 32);
        else if (k == 1)
            write_curve_json(a, "ClosedCurve", p, 2);
        else if (k == 2) {
            for (int i = 0; i < 40; i++) {
                double t = 2 * M_PI * i / 40.0;
                p[3 * i] = 10 * sin(t), p[3 * i + 1] = 5 * sin(2 * t), p[3 * i + 2] = 0;
            }
            write_curve_json(a, "ClosedCurve", p, 40);
        } else
            write_curve_json(a, "ClosedCurve", p, 32);
        if (k >= 3) {
            write_curve_json(f, "ClosedCurve", q, 32);
            double com[6] = {10, 0, 0, 6, 0, -8};
            if (k == 3)
                com[2] = 2.5; /* 2.5 mm above the annulus: off both curves */
            write_curve_json(c, "Fiducial", com, 2);
            snprintf(extra, sizeof extra, "--free-edge %s --commissures %s", f, c);
        }
        remove(o);
        int rc = test_run(out, sizeof out, "%s/finesse-loft --annulus %s %s -o %s", test_bin_dir(), a, extra, o);
        TEST_CHECK(rc == 1, "%s: exit %d (%s)", cases[k].what, rc, out);
        TEST_CHECK(strstr(out, cases[k].expect) != NULL, "%s: message '%s'", cases[k].what, out);
        TEST_CHECK(strstr(out, "error:") != NULL && !test_file_exists(o), "%s: nothing written", cases[k].what);
    }
    /* usage errors exit 2 */
    int rc = test_run(out, sizeof out, "%s/finesse-loft --bogus", test_bin_dir());
    TEST_CHECK(rc == 2, "unknown option exit %d", rc);
    rc = test_run(out, sizeof out, "%s/finesse-synth tc4 -o %s/x", test_bin_dir(), d);
    TEST_CHECK(rc == 2, "synth tc4 exit %d", rc);
}

/* A .vtk of the tc3 loft, imported with the curves, gets the same node tags. */
static void test_import_vtk(void)
{
    char dir[600], vtk[700];
    snprintf(dir, sizeof dir, "%s/tc3", test_tmp_dir());
    snprintf(vtk, sizeof vtk, "%s/loft.vtk", dir);
    TEST_CHECK(test_run(out, sizeof out, "%s/finesse-synth tc3 -o %s -q", test_bin_dir(), dir) == 0, "%s", out);
    TEST_CHECK(test_run(out, sizeof out, "%s/finesse-loft -c %s/case.ini -o %s -q", test_bin_dir(), dir, vtk) == 0,
               "%s", out);
    int rc = test_run(out, sizeof out, "%s/finesse-loft -c %s/case.ini --import %s -o %s/imported.vtkhdf",
                      test_bin_dir(), dir, vtk, dir);
    TEST_CHECK(rc == 0, "import exit %d: %s", rc, out);
    TEST_CHECK(strstr(out, "annulus agrees with the input file's own tags at 3450 of 3450") &&
                   strstr(out, "free_edge agrees with the input file's own tags at 3450 of 3450"),
               "same annulus and free-edge nodes: %s", out);
}

static double similarity_scale = 1.05;
static void similarity(const double *x, double *y)
{
    /* rotation by 0.3 rad about z, then about x by 0.2 rad, scale, translate */
    double c = cos(0.3), s = sin(0.3), a[3] = {c * x[0] - s * x[1], s * x[0] + c * x[1], x[2]};
    double c2 = cos(0.2), s2 = sin(0.2), b[3] = {a[0], c2 * a[1] - s2 * a[2], s2 * a[1] + c2 * a[2]};
    y[0] = similarity_scale * b[0] + 0.7, y[1] = similarity_scale * b[1] - 1.1, y[2] = similarity_scale * b[2] + 2.3;
}

/* Write the markup of @p src moved by similarity() to @p dst; 0 on success. */
static int write_similar_markup(const char *src, const char *dst)
{
    fin_markup *m = NULL;
    if (fin_markup_read(src, 0, &m) != FIN_OK)
        return 1;
    for (size_t i = 0; i < m->n_points; i++) {
        double y[3];
        similarity(m->points + 3 * i, y);
        memcpy(m->points + 3 * i, y, sizeof y);
    }
    int rc = fin_markup_write(m, dst) != FIN_OK;
    fin_markup_destroy(&m);
    return rc;
}

/* finesse-annulus reproduces a rigid motion + uniform scaling of the annulus at
 * every annulus node to 1e-9 mm: the whole construction is similarity
 * equivariant (curve.h), so only Newton tolerances (1e-14 relative) and
 * round-off remain; the markup files keep 17 digits. */
static void test_annulus_similarity_files(void)
{
    char dir[600], path[800];
    snprintf(dir, sizeof dir, "%s/tc3", test_tmp_dir());
    TEST_CHECK(synth_and_loft(3, dir, "-q") == 0, "%s", out);
    char src[800];
    snprintf(src, sizeof src, "%s/annulus.mrk.json", dir);
    snprintf(path, sizeof path, "%s/systolic.mrk.json", dir);
    TEST_CHECK(write_similar_markup(src, path) == 0, "moved annulus %s", path);
    int rc = test_run(out, sizeof out, "%s/finesse-annulus -c %s/case.ini --mesh %s/mesh.vtkhdf --systolic %s -o %s/disp.vtkhdf",
                      test_bin_dir(), dir, dir, path, dir);
    TEST_CHECK(rc == 0, "annulus exit %d: %s", rc, out);
    TEST_CHECK(strstr(out, "perimeter: diastolic") != NULL, "report: %s", out);
    snprintf(path, sizeof path, "%s/disp.vtkhdf", dir);
    fin_mesh *mesh = NULL;
    TEST_OK(fin_mesh_read(path, &mesh));
    const fin_array *u = fin_mesh_point_array(mesh, "annulus_displacement"), *tag = fin_mesh_point_array(mesh, "annulus");
    TEST_CHECK(u && u->components == 3 && tag, "annulus_displacement array");
    double worst = 0;
    for (size_t i = 0; i < mesh->n_points; i++) {
        double y[3];
        similarity(mesh->points + 3 * i, y);
        for (int k = 0; k < 3; k++) {
            double e = tag->ints[i] ? fabs(mesh->points[3 * i + k] + u->reals[3 * i + k] - y[k])
                                    : fabs(u->reals[3 * i + k]);
            if (e > worst)
                worst = e;
        }
    }
    TEST_CHECK(worst < 1e-9, "similarity reproduced to %.3g mm (bound 1e-9 mm), zero off the annulus", worst);
    json_t *info = json_object_get(mesh->metadata, "annulus");
    TEST_CLOSE(json_real_value(json_object_get(info, "perimeter_systolic_mm")) /
                   json_real_value(json_object_get(info, "perimeter_diastolic_mm")),
               similarity_scale, 1e-12, 0, "perimeters scale exactly");
    fin_mesh_destroy(&mesh);
}

/* finesse-annulus --free-edge: the same similarity applied to TC3's free-edge curve
 * is reproduced at every free-edge node off the annulus to 1e-9 mm (same reason as
 * above), in the point array "displacement" that finesse-forward --free-edge reads;
 * zero elsewhere.  Without a systolic free edge it refuses, naming the keys, and
 * writes nothing; a systolic edge 15 % shorter than the diastolic one is warned about
 * (bound 8 %), one 5 % longer is not. */
static void test_free_edge_similarity_files(void)
{
    char dir[600], path[800], disp[800];
    snprintf(dir, sizeof dir, "%s/tc3fe", test_tmp_dir());
    TEST_CHECK(synth_and_loft(3, dir, "-q") == 0, "%s", out);
    snprintf(disp, sizeof disp, "%s/fe-disp.vtkhdf", dir);
    int rc = test_run(out, sizeof out, "%s/finesse-annulus --free-edge -c %s/case.ini --mesh %s/mesh.vtkhdf -o %s",
                      test_bin_dir(), dir, dir, disp);
    TEST_CHECK(rc == 2 && strstr(out, "systolic_free_edge") && !test_file_exists(disp),
               "no systolic free edge: exit %d, %s", rc, out);
    char src[800];
    snprintf(src, sizeof src, "%s/free_edge.mrk.json", dir);
    snprintf(path, sizeof path, "%s/free_edge_systole.mrk.json", dir);
    TEST_CHECK(write_similar_markup(src, path) == 0, "moved free edge %s", path);
    rc = test_run(out, sizeof out,
                  "%s/finesse-annulus --free-edge -c %s/case.ini --mesh %s/mesh.vtkhdf --set case.systolic_free_edge=%s -o %s",
                  test_bin_dir(), dir, dir, path, disp);
    TEST_CHECK(rc == 0, "free-edge exit %d: %s", rc, out);
    TEST_CHECK(strstr(out, "free edge nodes") != NULL, "report: %s", out);
    fin_mesh *mesh = NULL;
    TEST_OK(fin_mesh_read(disp, &mesh));
    const fin_array *u = fin_mesh_point_array(mesh, "displacement"), *fe = fin_mesh_point_array(mesh, "free_edge"),
                    *ann = fin_mesh_point_array(mesh, "annulus");
    TEST_CHECK(u && u->components == 3 && fe && ann, "displacement array");
    if (!u || !fe || !ann) {
        fin_mesh_destroy(&mesh);
        return;
    }
    double worst = 0;
    size_t mapped = 0;
    for (size_t i = 0; i < mesh->n_points; i++) {
        int on = fe->ints[i] && !ann->ints[i];
        double y[3];
        similarity(mesh->points + 3 * i, y);
        mapped += on;
        for (int k = 0; k < 3; k++) {
            double e = on ? fabs(mesh->points[3 * i + k] + u->reals[3 * i + k] - y[k]) : fabs(u->reals[3 * i + k]);
            if (e > worst)
                worst = e;
        }
    }
    TEST_CHECK(mapped > 10, "%zu free-edge nodes mapped", mapped);
    TEST_CHECK(worst < 1e-9, "similarity reproduced to %.3g mm (bound 1e-9 mm), zero off the free edge", worst);
    json_t *info = json_object_get(mesh->metadata, "free_edge");
    TEST_CHECK(json_integer_value(json_object_get(info, "free_edge_nodes")) == (json_int_t)mapped,
               "metadata free_edge_nodes");
    fin_mesh_destroy(&mesh);
    TEST_CHECK(!strstr(out, "shorter"), "no shortening warning at scale %.2f: %s", similarity_scale, out);
    /* a systolic edge 15 % shorter (scale 0.85) is mapped, with a warning naming the file */
    double saved = similarity_scale;
    similarity_scale = 0.85;
    TEST_CHECK(write_similar_markup(src, path) == 0, "shrunk free edge %s", path);
    similarity_scale = saved;
    rc = test_run(out, sizeof out,
                  "%s/finesse-annulus --free-edge -c %s/case.ini --mesh %s/mesh.vtkhdf --set case.systolic_free_edge=%s -o %s",
                  test_bin_dir(), dir, dir, path, disp);
    TEST_CHECK(rc == 0 && strstr(out, "15 % shorter") && strstr(out, path), "shrunk edge: exit %d, %s", rc, out);
}

/* finesse-target --free-edge-curve: the diastolic free-edge curve carried with a
 * forward's motion along the mesh's free-edge edges.  A translation is carried
 * exactly (1e-12 mm: the interpolated displacement is the constant); a similarity
 * y = M X + c within |M - I| d of the exact image, d the control point's distance
 * from the free-edge chords (reported; q - p of the projection), with |M - I| <=
 * 1.05 (0.3 + 0.2) + 0.05 = 0.575 for the rotations and scale of similarity(). */
/* The motion the carry test applies: a translation, or similarity(). */
static void carry_motion(int translate_only, const double *x, double *y)
{
    if (translate_only)
        y[0] = x[0] + 0.7, y[1] = x[1] - 1.1, y[2] = x[2] + 2.3;
    else
        similarity(x, y);
}

/* Write DIR/moved-T.vtkhdf: the case's mesh with carry_motion() as its displacement. */
static void write_moved_forward(const char *dir, int translate_only, char *fwd, size_t size)
{
    char path[800];
    fin_mesh *mesh = NULL;
    snprintf(path, sizeof path, "%s/mesh.vtkhdf", dir);
    TEST_OK(fin_mesh_read(path, &mesh));
    fin_array *u = NULL;
    TEST_OK(fin_mesh_add_point_array(mesh, "displacement", FIN_ARRAY_REAL, 3, &u));
    for (size_t i = 0; i < mesh->n_points; i++) {
        double y[3], *x = mesh->points + 3 * i;
        carry_motion(translate_only, x, y);
        for (int k = 0; k < 3; k++)
            u->reals[3 * i + k] = y[k] - x[k];
    }
    snprintf(fwd, size, "%s/moved-%d.vtkhdf", dir, translate_only);
    TEST_OK(fin_mesh_write(mesh, fwd, FIN_SPACE_LPS));
    fin_mesh_destroy(&mesh);
}

static void carry_case(const char *dir, int translate_only, double *worst, double *max_off, size_t *n, int *ok)
{
    char path[800], fwd[800], curve[800];
    *ok = 0;
    write_moved_forward(dir, translate_only, fwd, sizeof fwd);
    snprintf(curve, sizeof curve, "%s/carried-%d.mrk.json", dir, translate_only);
    int rc = test_run(out, sizeof out, "%s/finesse-target %s -o %s/t-%d.vtk --free-edge %s/free_edge.mrk.json "
                      "--free-edge-curve %s", test_bin_dir(), fwd, dir, translate_only, dir, curve);
    TEST_CHECK(rc == 0, "carry exit %d: %s", rc, out);
    const char *off = strstr(out, "mm off the free edge");
    const char *up = strstr(out, "up to ");
    *max_off = up && off ? atof(up + 6) : HUGE_VAL;
    fin_markup *dia = NULL, *sys = NULL;
    snprintf(path, sizeof path, "%s/free_edge.mrk.json", dir);
    TEST_OK(fin_markup_read(path, 0, &dia));
    if (fin_markup_read(curve, 0, &sys) != FIN_OK || sys->n_points != dia->n_points || sys->type != dia->type) {
        TEST_CHECK(0, "carried curve %s unreadable or of another size/type", curve);
        fin_markup_destroy(&dia);
        fin_markup_destroy(&sys);
        return;
    }
    *worst = 0;
    *n = dia->n_points;
    for (size_t j = 0; j < dia->n_points; j++) {
        double y[3], *x = dia->points + 3 * j;
        carry_motion(translate_only, x, y);
        double e = sqrt(pow(sys->points[3 * j] - y[0], 2) + pow(sys->points[3 * j + 1] - y[1], 2) +
                        pow(sys->points[3 * j + 2] - y[2], 2));
        if (e > *worst)
            *worst = e;
    }
    fin_markup_destroy(&dia);
    fin_markup_destroy(&sys);
    *ok = 1;
}

static void test_target_free_edge_curve(void)
{
    char dir[600];
    snprintf(dir, sizeof dir, "%s/tc3carry", test_tmp_dir());
    TEST_CHECK(synth_and_loft(3, dir, "-q") == 0, "%s", out);
    double worst = 0, max_off = 0;
    size_t n = 0;
    int ok = 0;
    carry_case(dir, 1, &worst, &max_off, &n, &ok);
    if (ok)
        TEST_CHECK(n >= 3 && worst < 1e-12, "translation carried to %.3g mm (bound 1e-12) over %zu points", worst, n);
    carry_case(dir, 0, &worst, &max_off, &n, &ok);
    if (ok)
        TEST_CHECK(max_off < 0.5 && worst <= 0.575 * max_off + 1e-12,
                   "similarity carried to %.3g mm, bound 0.575 x %.3g mm off the chords", worst, max_off);
    /* refused: the option alone, and a mesh without free-edge tags */
    int rc = test_run(out, sizeof out, "%s/finesse-target %s/mesh.vtkhdf -o %s/x.vtk --free-edge-curve %s/x.mrk.json",
                      test_bin_dir(), dir, dir, dir);
    TEST_CHECK(rc == 2 && strstr(out, "go together"), "option alone: exit %d, %s", rc, out);
}

/* Index of the point of @p m within @p tol of @p y, or -1. */
static long find_point(const fin_markup *m, const double y[3], double tol)
{
    for (size_t j = 0; j < m->n_points; j++)
        if (sqrt(fin_geom_distance2(m->points + 3 * j, y)) <= tol)
            return (long)j;
    return -1;
}

/* Renumber the nodes of @p mesh by i -> (k i + 3) mod n (k coprime to n, about n/2):
 * points, point arrays, node sets and connectivity, so that no two nodes keep their
 * neighbours' numbers (the loft numbers free-edge nodes along the edge). */
static void shuffle_nodes(fin_mesh *mesh)
{
    size_t n = mesh->n_points, k = n / 2 + 1;
    for (size_t a = k, b = n; b;) { /* gcd(k, n) */
        size_t r = a % b;
        a = b, b = r;
        if (!b && a != 1)
            k++, a = k, b = n;
    }
    size_t *perm = fin_malloc(n * sizeof *perm);
    double *tmp = fin_malloc(3 * n * sizeof *tmp);
    for (size_t i = 0; i < n; i++)
        perm[i] = (k * i + 3) % n;
    memcpy(tmp, mesh->points, 3 * n * sizeof *tmp);
    for (size_t i = 0; i < n; i++)
        memcpy(mesh->points + 3 * perm[i], tmp + 3 * i, 3 * sizeof *tmp);
    for (size_t a = 0; a < mesh->point_data.count; a++) {
        fin_array *arr = mesh->point_data.items[a];
        size_t c = (size_t)arr->components, bytes = c * (arr->type == FIN_ARRAY_INT ? sizeof(int) : sizeof(double));
        unsigned char *data = arr->type == FIN_ARRAY_INT ? (unsigned char *)arr->ints : (unsigned char *)arr->reals;
        unsigned char *copy = fin_malloc(n * bytes);
        memcpy(copy, data, n * bytes);
        for (size_t i = 0; i < n; i++)
            memcpy(data + perm[i] * bytes, copy + i * bytes, bytes);
        fin_free(copy);
    }
    for (size_t t = 0; t < mesh->node_sets.count; t++)
        for (size_t j = 0; j < mesh->node_sets.items[t]->count; j++)
            mesh->node_sets.items[t]->ids[j] = (int64_t)perm[mesh->node_sets.items[t]->ids[j]];
    for (int64_t j = 0; j < mesh->offsets[mesh->n_cells]; j++)
        mesh->connectivity[j] = (int64_t)perm[mesh->connectivity[j]];
    fin_free(perm);
    fin_free(tmp);
}

/* finesse-target --dense: the carried curve is the mesh's free-edge polyline.  Under
 * a translation (carried exactly, 1e-12 mm) every point is a moved free-edge node and
 * each node appears once (counts); consecutive points are at most the longest
 * free-edge edge apart (a wrong order would jump across the valve), and the closed
 * polyline is exactly as long as the mesh's free edge (1e-9 relative: the same edges
 * summed in another order); the commissures are carried with the same exactness.  The
 * mesh's nodes are renumbered first, so that the order is the stage's, not the loft's.
 * A point list given as the curve is refused and nothing is written. */
static void test_target_dense_curve(void)
{
    char dir[600], fwd[800], path[800];
    snprintf(dir, sizeof dir, "%s/tc3dense", test_tmp_dir());
    TEST_CHECK(synth_and_loft(3, dir, "-q") == 0, "%s", out);
    fin_mesh *mesh = NULL;
    snprintf(path, sizeof path, "%s/mesh.vtkhdf", dir);
    TEST_OK(fin_mesh_read(path, &mesh));
    shuffle_nodes(mesh); /* (else node order alone would pass the order checks) */
    TEST_OK(fin_mesh_write(mesh, path, FIN_SPACE_LPS));
    fin_mesh_destroy(&mesh);
    write_moved_forward(dir, 1, fwd, sizeof fwd);
    int rc = test_run(out, sizeof out, "%s/finesse-target %s -o %s/t.vtk --free-edge %s/free_edge.mrk.json "
                      "--free-edge-curve %s/dense.mrk.json --dense --commissures %s/commissures_free_edge.mrk.json "
                      "--systolic-commissures %s/comm.mrk.json", test_bin_dir(), fwd, dir, dir, dir, dir, dir);
    TEST_CHECK(rc == 0, "dense carry exit %d: %s", rc, out);
    fin_markup *dense = NULL, *comm = NULL, *comm_sys = NULL;
    snprintf(path, sizeof path, "%s/mesh.vtkhdf", dir);
    TEST_OK(fin_mesh_read(path, &mesh));
    snprintf(path, sizeof path, "%s/dense.mrk.json", dir);
    TEST_OK(fin_markup_read(path, 0, &dense));
    snprintf(path, sizeof path, "%s/commissures_free_edge.mrk.json", dir);
    TEST_OK(fin_markup_read(path, 0, &comm));
    snprintf(path, sizeof path, "%s/comm.mrk.json", dir);
    TEST_OK(fin_markup_read(path, 0, &comm_sys));
    const fin_array *fe = fin_mesh_point_array(mesh, "free_edge");
    TEST_CHECK(fe != NULL, "free_edge tag");
    if (!fe) {
        fin_mesh_destroy(&mesh);
        return;
    }
    size_t nodes = 0, node_hits = 0;
    unsigned char *used = fin_calloc(dense->n_points + 1, 1);
    for (size_t i = 0; i < mesh->n_points; i++) {
        if (!fe->ints[i])
            continue;
        nodes++;
        double y[3];
        carry_motion(1, mesh->points + 3 * i, y);
        long k = find_point(dense, y, 1e-12);
        if (k >= 0 && !used[k])
            used[k] = 1, node_hits++;
    }
    fin_free(used);
    fin_edge *edges = NULL;
    size_t n_edges = 0;
    double longest = 0, mesh_length = 0;
    TEST_OK(fin_mesh_edges(mesh, &edges, &n_edges, NULL));
    for (size_t e = 0; e < n_edges; e++) {
        if (edges[e].cell[1] >= 0 || !fe->ints[edges[e].a] || !fe->ints[edges[e].b])
            continue;
        double d = sqrt(fin_geom_distance2(mesh->points + 3 * edges[e].a, mesh->points + 3 * edges[e].b));
        mesh_length += d;
        longest = d > longest ? d : longest;
    }
    fin_free(edges);
    double dense_length = 0, widest = 0;
    for (size_t j = 0; j < dense->n_points; j++) {
        double d = sqrt(fin_geom_distance2(dense->points + 3 * j, dense->points + 3 * ((j + 1) % dense->n_points)));
        dense_length += d;
        widest = d > widest ? d : widest;
    }
    TEST_CHECK(nodes > 10 && node_hits == nodes && dense->n_points == nodes,
               "%zu of %zu free-edge nodes carried exactly, %zu points", node_hits, nodes, dense->n_points);
    TEST_CHECK(widest <= longest + 1e-9, "consecutive points %.3f mm apart, longest free-edge edge %.3f mm", widest,
               longest);
    TEST_CLOSE(dense_length, mesh_length, 0, 1e-9, "dense polyline = the mesh's free edge");
    TEST_CHECK(comm_sys->n_points == comm->n_points, "%zu commissures carried of %zu", comm_sys->n_points,
               comm->n_points);
    for (size_t j = 0; j < comm->n_points && j < comm_sys->n_points; j++) {
        double y[3];
        carry_motion(1, comm->points + 3 * j, y);
        TEST_CHECK(sqrt(fin_geom_distance2(comm_sys->points + 3 * j, y)) < 1e-12, "commissure %zu carried exactly",
                   j + 1);
    }
    fin_mesh_destroy(&mesh);
    fin_markup_destroy(&dense);
    fin_markup_destroy(&comm);
    fin_markup_destroy(&comm_sys);
    /* refused: --dense alone; a point list as the curve (nothing written) */
    rc = test_run(out, sizeof out, "%s/finesse-target %s -o %s/x.vtk --dense", test_bin_dir(), fwd, dir);
    TEST_CHECK(rc == 2 && strstr(out, "--dense"), "--dense alone: exit %d, %s", rc, out);
    snprintf(path, sizeof path, "%s/y.vtk", dir);
    rc = test_run(out, sizeof out, "%s/finesse-target %s -o %s --free-edge %s/commissures_free_edge.mrk.json "
                  "--free-edge-curve %s/y.mrk.json --dense", test_bin_dir(), fwd, path, dir, dir);
    TEST_CHECK(rc == 1 && strstr(out, "point list") && !test_file_exists(path), "point list densified: exit %d, %s",
               rc, out);
}

/* finesse-annulus --free-edge --systolic-from-target: the systolic free edge read off a
 * target surface (its boundary loop farthest from the systolic annulus), commissures
 * estimated where it comes nearest the annulus.  TC3 moved by similarity(): the target
 * (not re-meshed) is the similarity image of the mesh, so its free-edge loop is the
 * image of the mesh's free-edge polyline, and the nearest-annulus estimate commutes
 * with the similarity (distances scale by 1.05): the free-edge nodes land on their
 * images up to the difference between arc fractions along the case's 40-point spline
 * and along the node polyline (bound 0.05 mm; 0.015 mm measured on the 2 mm mesh).
 * The commissures are estimated the same way at both frames (so the similarity holds
 * whatever the estimator's offset); on the diastolic frame the estimate lands within
 * one free-edge element (1 mm) of the given commissures (0.63 mm measured: TC3's free
 * edge comes nearest the annulus just beside them).  A hole in the target is a short
 * third loop, warned about and ignored.  A target with one boundary loop (TC1's disc)
 * is refused, nothing written; the option without --free-edge is a usage error. */
static void test_free_edge_from_target(void)
{
    char dir[600], fwd[800], path[800], disp[800], sysann[800], src[800];
    snprintf(dir, sizeof dir, "%s/tc3target", test_tmp_dir());
    TEST_CHECK(synth_and_loft(3, dir, "-q") == 0, "%s", out);
    write_moved_forward(dir, 0, fwd, sizeof fwd);
    int rc = test_run(out, sizeof out, "%s/finesse-target %s -o %s/target.vtk -q", test_bin_dir(), fwd, dir);
    TEST_CHECK(rc == 0, "target exit %d: %s", rc, out);
    snprintf(src, sizeof src, "%s/annulus.mrk.json", dir);
    snprintf(sysann, sizeof sysann, "%s/annulus_systole.mrk.json", dir);
    TEST_CHECK(write_similar_markup(src, sysann) == 0, "moved annulus %s", sysann);
    snprintf(disp, sizeof disp, "%s/fe.vtkhdf", dir);
    rc = test_run(out, sizeof out, "%s/finesse-annulus --free-edge -c %s/case.ini --mesh %s/mesh.vtkhdf "
                  "--systolic-from-target %s/target.vtk --systolic-annulus %s -o %s", test_bin_dir(), dir, dir, dir,
                  sysann, disp);
    const char *within = strstr(out, "mm (along the curve)");
    while (within && within > out && within[-1] != 'n') /* back to "within " */
        within--;
    double moved = within ? atof(within + 1) : HUGE_VAL;
    TEST_CHECK(rc == 0 && strstr(out, "boundary loop") && moved < 1.0,
               "exit %d, diastolic estimate %.3g mm from the given commissures (bound 1 mm): %s", rc, moved, out);
    fin_mesh *mesh = NULL;
    if (rc == 0 && fin_mesh_read(disp, &mesh) == FIN_OK) {
        const fin_array *u = fin_mesh_point_array(mesh, "displacement"), *fe = fin_mesh_point_array(mesh, "free_edge"),
                        *ann = fin_mesh_point_array(mesh, "annulus");
        double worst = 0;
        size_t mapped = 0;
        for (size_t i = 0; u && fe && ann && i < mesh->n_points; i++) {
            if (!fe->ints[i] || ann->ints[i])
                continue;
            double y[3];
            similarity(mesh->points + 3 * i, y);
            mapped++;
            for (int k = 0; k < 3; k++)
                worst = fmax(worst, fabs(mesh->points[3 * i + k] + u->reals[3 * i + k] - y[k]));
        }
        TEST_CHECK(mapped > 10 && worst < 0.05, "%zu free-edge nodes within %.4f mm of their images (bound 0.05)",
                   mapped, worst);
        fin_mesh_destroy(&mesh);
    }
    /* a hole in the target (one triangle away from every boundary) is a third, short
     * loop: warned about and ignored, the mapped free edge unchanged (1e-12 mm) */
    fin_mesh *tgt = NULL, *holed = NULL, *mesh0 = NULL, *with_hole = NULL;
    snprintf(path, sizeof path, "%s/target.vtk", dir);
    TEST_OK(fin_mesh_read(path, &tgt));
    snprintf(path, sizeof path, "%s/mesh.vtkhdf", dir);
    TEST_OK(fin_mesh_read(path, &mesh0));
    const fin_array *fe0 = fin_mesh_point_array(mesh0, "free_edge"), *an0 = fin_mesh_point_array(mesh0, "annulus");
    size_t hole = tgt->n_cells;
    for (size_t c = tgt->n_cells / 2; c < tgt->n_cells && hole == tgt->n_cells; c++) {
        const int64_t *ids = fin_mesh_cell_points(tgt, c);
        int inner = 1;
        for (size_t k = 0; k < fin_mesh_cell_size(tgt, c); k++) /* (unremeshed: the mesh's own node ids) */
            inner = inner && !fe0->ints[ids[k]] && !an0->ints[ids[k]];
        if (inner)
            hole = c;
    }
    TEST_OK(fin_mesh_create(&holed));
    TEST_OK(fin_mesh_set_points(holed, tgt->n_points, tgt->points));
    for (size_t c = 0; c < tgt->n_cells; c++)
        if (c != hole)
            TEST_OK(fin_mesh_add_cell(holed, FIN_CELL_TRIANGLE, 3, fin_mesh_cell_points(tgt, c)));
    snprintf(path, sizeof path, "%s/target-hole.vtk", dir);
    TEST_OK(fin_mesh_write(holed, path, FIN_SPACE_LPS));
    char disp2[800];
    snprintf(disp2, sizeof disp2, "%s/fe-hole.vtkhdf", dir);
    rc = test_run(out, sizeof out, "%s/finesse-annulus --free-edge -c %s/case.ini --mesh %s/mesh.vtkhdf "
                  "--systolic-from-target %s --systolic-annulus %s -o %s", test_bin_dir(), dir, dir, path, sysann,
                  disp2);
    TEST_CHECK(hole < tgt->n_cells && rc == 0 && strstr(out, "3 boundary loops"), "holed target: exit %d, %s", rc,
               out);
    if (rc == 0 && fin_mesh_read(disp, &mesh) == FIN_OK && fin_mesh_read(disp2, &with_hole) == FIN_OK) {
        const fin_array *u1 = fin_mesh_point_array(mesh, "displacement"),
                        *u2 = fin_mesh_point_array(with_hole, "displacement");
        double diff = 0;
        for (size_t i = 0; u1 && u2 && i < 3 * mesh->n_points; i++)
            diff = fmax(diff, fabs(u1->reals[i] - u2->reals[i]));
        TEST_CHECK(u1 && u2 && diff < 1e-12, "free edge with a hole in the target moved by %.3g mm", diff);
    }
    fin_mesh_destroy(&mesh);
    fin_mesh_destroy(&with_hole);
    fin_mesh_destroy(&tgt);
    fin_mesh_destroy(&holed);
    fin_mesh_destroy(&mesh0);
    /* a disc has one boundary loop: nothing to tell the free edge from the annulus by */
    char disc[600];
    snprintf(disc, sizeof disc, "%s/tc1disc", test_tmp_dir());
    TEST_CHECK(synth_and_loft(1, disc, "-q") == 0, "%s", out);
    write_moved_forward(disc, 1, fwd, sizeof fwd);
    rc = test_run(out, sizeof out, "%s/finesse-target %s -o %s/target.vtk -q", test_bin_dir(), fwd, disc);
    TEST_CHECK(rc == 0, "disc target exit %d: %s", rc, out);
    snprintf(path, sizeof path, "%s/fe-disc.vtkhdf", dir);
    rc = test_run(out, sizeof out, "%s/finesse-annulus --free-edge -c %s/case.ini --mesh %s/mesh.vtkhdf "
                  "--systolic-from-target %s/target.vtk --systolic-annulus %s -o %s", test_bin_dir(), dir, dir, disc,
                  sysann, path);
    TEST_CHECK(rc == 1 && strstr(out, "1 boundary loop") && strstr(out, "target.vtk") && !test_file_exists(path),
               "one-loop target: exit %d, %s", rc, out);
    /* the option without --free-edge is a usage error */
    rc = test_run(out, sizeof out, "%s/finesse-annulus -c %s/case.ini --mesh %s/mesh.vtkhdf --systolic-from-target "
                  "%s/target.vtk -o %s", test_bin_dir(), dir, dir, dir, path);
    TEST_CHECK(rc == 2 && strstr(out, "--free-edge"), "option alone: exit %d, %s", rc, out);
}

/* finesse-target: re-meshed, noisy, with regions removed. */
static void test_target(void)
{
    char dir[600], path[800], fwd[800];
    snprintf(dir, sizeof dir, "%s/tc3", test_tmp_dir());
    TEST_CHECK(synth_and_loft(3, dir, "-q") == 0, "%s", out);
    snprintf(path, sizeof path, "%s/mesh.vtkhdf", dir);
    fin_mesh *mesh = NULL, *target = NULL;
    TEST_OK(fin_mesh_read(path, &mesh));
    fin_array *u = NULL;
    TEST_OK(fin_mesh_add_point_array(mesh, "displacement", FIN_ARRAY_REAL, 3, &u));
    for (size_t i = 0; i < mesh->n_points; i++) {
        const double *x = mesh->points + 3 * i;
        u->reals[3 * i + 2] = 0.02 * (x[0] * x[0] + x[1] * x[1]) * (1 + 0.1 * x[2]);
        u->reals[3 * i] = 0.05 * x[1];
    }
    snprintf(fwd, sizeof fwd, "%s/forward.vtkhdf", dir);
    TEST_OK(fin_mesh_write(mesh, fwd, FIN_SPACE_LPS));
    double *x = NULL;
    TEST_OK(fin_mesh_current_points(mesh, &x));
    fin_mesh_quality q;
    fin_mesh *deformed = NULL;
    TEST_OK(fin_mesh_copy(mesh, &deformed));
    memcpy(deformed->points, x, 3 * mesh->n_points * sizeof *x);
    TEST_OK(fin_mesh_quality_compute(deformed, &q));
    /* re-meshed, no noise */
    int rc = test_run(out, sizeof out, "%s/finesse-target %s -o %s/target.vtk --remesh", test_bin_dir(), fwd, dir);
    TEST_CHECK(rc == 0, "target exit %d: %s", rc, out);
    snprintf(path, sizeof path, "%s/target.vtk", dir);
    TEST_OK(fin_mesh_read(path, &target));
    fin_edge *edges = NULL;
    size_t n_edges = 0;
    TEST_OK(fin_mesh_edges(mesh, &edges, &n_edges, NULL));
    fin_free(edges);
    TEST_CHECK(target->n_points == mesh->n_cells + n_edges, "vertices: %zu cell centres + %zu edge midpoints, got %zu",
               mesh->n_cells, n_edges, target->n_points);
    fin_point_tree *tree = NULL;
    TEST_OK(fin_point_tree_create(mesh->n_points, x, NULL, &tree));
    double min_d2 = HUGE_VAL;
    for (size_t i = 0; i < target->n_points; i++) {
        double d2;
        fin_point_tree_nearest(tree, target->points + 3 * i, &d2);
        if (d2 < min_d2)
            min_d2 = d2;
    }
    fin_point_tree_destroy(&tree);
    /* the nearest vertex is an edge midpoint: half the shortest edge away */
    TEST_CHECK(sqrt(min_d2) >= 0.49 * q.min_edge, "no shared node: nearest %.4f mm, shortest edge %.4f mm",
               sqrt(min_d2), q.min_edge);
    fin_mesh_quality tq;
    TEST_OK(fin_mesh_quality_compute(target, &tq));
    /* area: only the corners at the boundary are cut (O(h^2) per boundary node), and
     * warped quads differ from their chords by O(h^2 curvature): within 1 %. */
    TEST_CLOSE(tq.area, q.area, 0, 0.01, "medial-dual re-mesh keeps the area but the boundary corners");
    TEST_CHECK(tq.n_inverted == 0 && tq.n_inconsistent == 0, "target triangles consistently oriented");
    /* every triangle carries the leaflet it was made from: a cell's diamonds (first
     * vertex its centre, id < n_cells) its label; a node's corner fan one of 1, 2 */
    const fin_array *mesh_leaflet = fin_mesh_cell_array(mesh, "leaflet");
    const fin_array *target_leaflet = fin_mesh_cell_array(target, "leaflet");
    TEST_CHECK(mesh_leaflet && target_leaflet && target_leaflet->type == FIN_ARRAY_INT,
               "leaflet cell array in the mesh and the re-meshed target");
    size_t diamonds = 0, wrong = 0;
    for (size_t t = 0; t < target->n_cells; t++) {
        int64_t first = fin_mesh_cell_points(target, t)[0];
        if (first < (int64_t)mesh->n_cells) {
            diamonds++;
            wrong += target_leaflet->ints[t] != mesh_leaflet->ints[first];
        } else
            wrong += target_leaflet->ints[t] != 1 && target_leaflet->ints[t] != 2;
    }
    TEST_CHECK(diamonds == (size_t)mesh->offsets[mesh->n_cells] && wrong == 0,
               "%zu diamonds (%lld expected: one per cell corner), %zu triangles with a wrong leaflet", diamonds,
               (long long)mesh->offsets[mesh->n_cells], wrong);
    fin_mesh_destroy(&target);
    /* noise: same seed, same surface; the offsets along the normals have std sigma */
    TEST_CHECK(test_run(out, sizeof out, "%s/finesse-target %s -o %s/n1.vtkhdf --remesh --noise 0.1 --seed 7",
                        test_bin_dir(), fwd, dir) == 0, "%s", out);
    TEST_CHECK(test_run(out, sizeof out, "%s/finesse-target %s -o %s/n2.vtkhdf --remesh --noise 0.1 --seed 7",
                        test_bin_dir(), fwd, dir) == 0, "%s", out);
    fin_mesh *n1 = NULL, *n2 = NULL, *clean = NULL;
    snprintf(path, sizeof path, "%s/n1.vtkhdf", dir);
    TEST_OK(fin_mesh_read(path, &n1));
    snprintf(path, sizeof path, "%s/n2.vtkhdf", dir);
    TEST_OK(fin_mesh_read(path, &n2));
    snprintf(path, sizeof path, "%s/target.vtk", dir);
    TEST_OK(fin_mesh_read(path, &clean));
    TEST_CHECK(n1->n_points == clean->n_points && memcmp(n1->points, n2->points, 3 * n1->n_points * sizeof(double)) == 0,
               "same seed, same noise");
    double sum2 = 0;
    for (size_t i = 0; i < n1->n_points; i++)
        for (int k = 0; k < 3; k++) {
            double dd = n1->points[3 * i + k] - clean->points[3 * i + k];
            sum2 += dd * dd;
        }
    double sd = sqrt(sum2 / (double)n1->n_points);
    /* ~6900 samples: the sample std is within 1/sqrt(2N) = 0.9 % of sigma (1 sd); 5 % is > 5 sd
     * (the .vtk text round trip adds < 1e-6 mm) */
    TEST_CLOSE(sd, 0.1, 0, 0.05, "noise standard deviation");
    fin_mesh_destroy(&n1);
    fin_mesh_destroy(&n2);
    fin_mesh_destroy(&clean);
    /* removal of the commissure cells */
    TEST_CHECK(test_run(out, sizeof out, "%s/finesse-target %s -o %s/cut.stl --remove commissure", test_bin_dir(),
                        fwd, dir) == 0, "%s", out);
    snprintf(path, sizeof path, "%s/cut.stl", dir);
    TEST_OK(fin_mesh_read(path, &target));
    size_t kept = 0;
    const fin_array *com = fin_mesh_cell_array(mesh, "commissure");
    for (size_t c = 0; c < mesh->n_cells; c++)
        kept += com->ints[c] == 0;
    TEST_CHECK(target->n_cells == 2 * kept, "plain split: 2 triangles per kept quad (%zu vs %zu)", target->n_cells,
               2 * kept);
    fin_mesh_destroy(&target);
    /* plain, as .vtk (which keeps cell arrays): triangles 2k and 2k + 1 are the k-th kept
     * quad's, with its leaflet label */
    TEST_CHECK(test_run(out, sizeof out, "%s/finesse-target %s -o %s/cut.vtk --remove commissure", test_bin_dir(),
                        fwd, dir) == 0, "%s", out);
    snprintf(path, sizeof path, "%s/cut.vtk", dir);
    TEST_OK(fin_mesh_read(path, &target));
    target_leaflet = fin_mesh_cell_array(target, "leaflet");
    TEST_CHECK(target_leaflet && target->n_cells == 2 * kept, "plain target with leaflet labels");
    wrong = 0;
    for (size_t c = 0, k = 0; c < mesh->n_cells; c++) {
        if (com->ints[c])
            continue;
        wrong += target_leaflet->ints[2 * k] != mesh_leaflet->ints[c];
        wrong += target_leaflet->ints[2 * k + 1] != mesh_leaflet->ints[c];
        k++;
    }
    TEST_CHECK(wrong == 0, "%zu plain triangles with another leaflet than their quad's", wrong);
    fin_mesh_destroy(&target);
    /* no displacement: refused, nothing written */
    rc = test_run(out, sizeof out, "%s/finesse-target %s/mesh.vtkhdf -o %s/bad.vtk", test_bin_dir(), dir, dir);
    snprintf(path, sizeof path, "%s/bad.vtk", dir);
    TEST_CHECK(rc == 1 && strstr(out, "displacement") && !test_file_exists(path), "no displacement refused: %s", out);
    fin_free(x);
    fin_mesh_destroy(&deformed);
    fin_mesh_destroy(&mesh);
}


/* --medial pulls the interior onto the surface and keeps the boundary on its curve;
 * a too strict min_scaled_jacobian is refused with nothing written. */
static void test_medial_and_refusal(void)
{
    const char *tmp = test_tmp_dir();
    char dir[600], medial[700], path[800];
    snprintf(dir, sizeof dir, "%s/tc1", tmp);
    TEST_CHECK(test_run(out, sizeof out, "%s/finesse-synth tc1 -o %s -q", test_bin_dir(), dir) == 0, "%s", out);
    /* medial surface: the plane z = 0.5 (two triangles, 40 mm square) */
    fin_mesh *plane = NULL;
    const double xyz[] = {-20, -20, 0.5, 20, -20, 0.5, 20, 20, 0.5, -20, 20, 0.5};
    const int64_t t0[] = {0, 1, 2}, t1[] = {0, 2, 3};
    TEST_OK(fin_mesh_create(&plane));
    TEST_OK(fin_mesh_set_points(plane, 4, xyz));
    TEST_OK(fin_mesh_add_cell(plane, FIN_CELL_TRIANGLE, 3, t0));
    TEST_OK(fin_mesh_add_cell(plane, FIN_CELL_TRIANGLE, 3, t1));
    snprintf(medial, sizeof medial, "%s/medial.stl", dir);
    TEST_OK(fin_mesh_write(plane, medial, FIN_SPACE_LPS));
    fin_mesh_destroy(&plane);
    int rc = test_run(out, sizeof out, "%s/finesse-loft -c %s/case.ini --medial %s -o %s/pulled.vtkhdf", test_bin_dir(),
                      dir, medial, dir);
    TEST_CHECK(rc == 0, "medial exit %d: %s", rc, out);
    snprintf(path, sizeof path, "%s/pulled.vtkhdf", dir);
    fin_mesh *mesh = NULL;
    TEST_OK(fin_mesh_read(path, &mesh));
    const fin_array *ann = fin_mesh_point_array(mesh, "annulus");
    for (size_t i = 0; i < mesh->n_points; i++) {
        double z = mesh->points[3 * i + 2];
        /* .stl stores float32: 0.5 is exact */
        TEST_CHECK(ann->ints[i] ? z == 0 : fabs(z - 0.5) < 1e-12, "node %zu at z %g (annulus %d)", i, z,
                   ann->ints[i]);
    }
    fin_mesh_destroy(&mesh);
    snprintf(path, sizeof path, "%s/strict.vtkhdf", dir);
    rc = test_run(out, sizeof out, "%s/finesse-loft -c %s/case.ini --set mesh.min_scaled_jacobian=0.99 -o %s",
                  test_bin_dir(), dir, path);
    TEST_CHECK(rc == 1 && strstr(out, "refusing to write") && !test_file_exists(path), "strict refusal: %s", out);
}


TEST_MAIN(TEST(test_cases_end_to_end), TEST(test_medial_and_refusal), TEST(test_loft_bad_inputs), TEST(test_import_vtk),
          TEST(test_annulus_similarity_files), TEST(test_free_edge_similarity_files), TEST(test_target_free_edge_curve),
          TEST(test_target_dense_curve),
          TEST(test_free_edge_from_target),
          TEST(test_target))
