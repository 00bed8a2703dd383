/* enforce.c: finesse-enforce, FINESSE step 2: shape enforcement of the
 * forward result onto the image-derived target surface (paper Section 2.1.2).
 *
 *   finesse-enforce FORWARD.vtkhdf TARGET -c CASE.ini -o enforced.vtkhdf
 *                   [--annulus annulus_disp.vtkhdf] [--free-edge free_edge.vtkhdf]
 *                   [--set section.key=value ...]
 *
 * Continues from the forward result (its displacement, director and EAS
 * state; the loads of the case are rebuilt from the same settings and held
 * at full value: pressure, CEF, annulus motion, chordae) and adds the
 * enforcement traction t = (lambda + eps g) n_FE on every face that is not
 * in an omitted region ([enforce] omit_regions).  The penalty is ramped in
 * over the pseudo-time of the enforcement step (Newton with adaptive steps,
 * newton.c); then augmented-Lagrangian passes update the multipliers
 * (lambda <- lambda + eps g) and solve again at the full penalty until the
 * relative change of the multiplier norm is below [enforce] al_tolerance,
 * the RMS gap stops falling (by less than al_tolerance relative: the target
 * cannot be matched closer, e.g. next to the fixed annulus or where the
 * target's facets and the FE faces differ; further passes would only grow
 * the multipliers there), or max_augmentations passes were made.  A pass
 * that made the RMS gap larger is undone.  A pass that fails to converge is
 * retried from the last converged state with the multiplier update halved
 * (damped), up to 2 times, each pass with a minimum step of 0.05 so that a
 * hopeless pass fails fast; then the run stops at the last converged pass
 * with a warning (the result is still the last converged state).
 * A dynamic case ([solver] analysis = dynamic, as the paper's) continues
 * dynamically from rest (zero velocity and acceleration): the penalty ramps in over [enforce] ramp_time of
 * time and the step lasts [enforce] duration, with the case's damping and
 * time steps (a static continuation of a closed TC2 stalled at 0.3 % of the
 * penalty ramp: the leaflets are too soft across the coaptation line for
 * load stepping); each augmentation is then a further quarter of [enforce]
 * duration at the full penalty (it only re-settles the state).
 * With a prescribed free edge and [enforce] free_edge = slide its nodes are
 * released and held on the mapped edge's curve instead, free along it
 * (edge_slide.h); after a CEF run (no prescribed edge) free_edge = slide with
 * --free-edge FILE pulls the free edge onto that file's curve, the pull ramped
 * in with the penalty; metadata "free_edge_slide" says how far they moved.
 *
 * Output: the reference mesh with "displacement" (from the reference,
 * diastolic mesh), "director", E1/E2 (core/strain.h), point arrays
 * "enforce_gap" (mm), "enforce_traction" (MPa), "enforce_omitted" (0/1), and
 * metadata "enforce": settings, the automatic and used penalty, per
 * augmentation the gap median/max, multiplier change, iterations and wall
 * time, and totals.
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#include "cli.h"
#include "config.h"
#include "edge_slide.h"
#include "enforcement.h"
#include "log.h"
#include "mesh.h"
#include "model.h"
#include "newton.h"
#include "setup.h"
#include "stage_options.h"
#include "surface_io.h"

#include <math.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define PROGRAM "finesse-enforce"
#define MAX_DAMPING 2

typedef struct enforce_ctrl {
    const char *forward_path;
    const char *target_path;
    fin_stage_options options;
    int help;
    int verbosity;
} enforce_ctrl;

static void usage(FILE *stream)
{
    fprintf(stream,
            "usage: " PROGRAM " FORWARD.vtkhdf TARGET -c CASE.ini -o enforced.vtkhdf\n"
            "                       [--annulus annulus_disp.vtkhdf] [--free-edge FILE] [--set section.key=value ...]\n"
            "                       [-v] [-q] [-h]\n"
            "Shape enforcement (FINESSE step 2): pull the forward result onto the target surface\n"
            "with the penalty traction t = (lambda + eps g) n_FE, then augmented-Lagrangian passes.\n"
            "  FORWARD              a finesse-forward result (displacement, director, eas_alpha)\n"
            "  TARGET               the target surface (.vtk .vtp .stl .ply .vtkhdf), same frame\n"
            "  -c, --config FILE    case settings ([enforce] and the loads of the forward run)\n"
            "  -o, --output FILE    result (.vtkhdf), written atomically\n"
            "  --annulus FILE       the annulus displacement the forward run used (annulus_motion)\n"
            "  --free-edge FILE     the free-edge displacement the forward run used (prescribed_free_edge):\n"
            "                       point array \"displacement\" on the same points\n"
            "                       ([enforce] free_edge = slide: held on its curve, free along it;\n"
            "                       after a CEF run: the free edge pulled onto that curve)\n"
            "  --set S.K=V          override one setting (repeatable)\n"
            "  -v, -q               more / less output;  -h  this help\n");
}

static int parse(int argc, char **argv, enforce_ctrl *c)
{
    fin_cli cli;
    fin_cli_init(&cli, PROGRAM, argc, argv);
    for (const char *arg; (arg = fin_cli_next(&cli));) {
        if (fin_cli_standard(&cli, arg) || fin_stage_option(&cli, arg, &c->options))
            continue;
        if (fin_cli_is_option(arg))
            fin_cli_unknown(&cli, arg);
        else
            fin_cli_positional(&cli, arg, 2, "FORWARD and TARGET");
    }
    c->help = cli.help;
    c->verbosity = cli.verbosity;
    if (c->help)
        return FIN_OK;
    if (fin_cli_require_positional(&cli, 2, "FORWARD and TARGET file names")) {
        c->forward_path = cli.positional[0];
        c->target_path = cli.positional[1];
    }
    fin_stage_require_output(&cli, &c->options, "enforced.vtkhdf");
    return fin_cli_status(&cli);
}

/* One augmentation record for the metadata. */
static json_t *pass_json(int pass, const fin_enforcement *e, const fin_newton_result *r,
                         double change, double seconds, const char *outcome)
{
    double median = 0.0, maximum = 0.0;
    fin_enforcement_gap_stats(e, &median, &maximum);
    return json_pack("{s:i,s:s,s:f,s:f,s:f,s:I,s:I,s:I,s:f}", "pass", pass, "outcome", outcome,
                     "gap_median_abs", median, "gap_max_abs", maximum, "multiplier_change", change,
                     "iterations", (json_int_t)r->total_iterations, "steps", (json_int_t)r->n_steps,
                     "points_without_hit", (json_int_t)e->misses, "wall_time", seconds);
}

/* Add one Newton solve's counters and timings to @p sum (the stage's totals are
 * over the penalty step and every augmentation attempt, not the last solve's). */
static void add_solve_counts(fin_newton_result *sum, const fin_newton_result *r)
{
    sum->total_iterations += r->total_iterations;
    sum->n_steps += r->n_steps;
    sum->seconds_total += r->seconds_total;
    sum->failed_attempts += r->failed_attempts;
    sum->assemblies += r->assemblies;
    sum->seconds_assembly += r->seconds_assembly;
    sum->contact_augmentations += r->contact_augmentations;
    sum->contact_unsettled += r->contact_unsettled;
    sum->contact_freezes += r->contact_freezes;
    sum->predictor_fallbacks += r->predictor_fallbacks;
    sum->solver.factorizations += r->solver.factorizations;
    sum->solver.symbolic_analyses += r->solver.symbolic_analyses;
    sum->solver.solves += r->solver.solves;
    sum->solver.seconds_symbolic += r->solver.seconds_symbolic;
    sum->solver.seconds_factor += r->solver.seconds_factor;
    sum->solver.seconds_solve += r->solver.seconds_solve;
    if (r->solver.last_method)
        sum->solver.last_method = r->solver.last_method;
}

static int run(const enforce_ctrl *c)
{
    int status = FIN_OK;
    fin_config *cfg = NULL;
    fin_mesh *forward = NULL, *out = NULL;
    fin_model *model = NULL;
    fin_enforcement *enforcement = NULL;
    fin_edge_slide *edge_slide = NULL;
    double *curve = NULL; /* free_edge = slide after a CEF run: the curve's displacement */
    fin_newton_result result;
    fin_setup_info setup;
    double *saved_state = NULL, *saved_alpha = NULL, *saved_lambda = NULL;
    double *gap = NULL, *traction = NULL;
    int *omitted = NULL;
    json_t *passes = json_array(), *meta = NULL;
    double t_begin = omp_get_wtime();
    memset(&result, 0, sizeof result);

    FIN_TRY(fin_config_load(c->options.config_path, c->options.n_sets, c->options.sets, &cfg));
    /* this stage's own contact switch and damping, where the case sets them */
    const char *enforce_contact = fin_config_string(cfg, "enforce", "contact");
    if (strcmp(enforce_contact, "forward") != 0)
        FIN_TRY(fin_config_set(cfg, strcmp(enforce_contact, "yes") == 0 ? "contact.enabled=yes"
                                                                         : "contact.enabled=no"));
    double enforce_alpha = fin_config_real(cfg, "enforce", "rayleigh_alpha");
    if (enforce_alpha > 0.0) {
        char assignment[96];
        snprintf(assignment, sizeof assignment, "solver.rayleigh_alpha=%.17g 1/s", enforce_alpha);
        FIN_TRY(fin_config_set(cfg, assignment));
    }
    FIN_TRY(fin_mesh_read(c->forward_path, &forward));
    /* free_edge = slide after a CEF run (no prescribed edge): --free-edge gives the
     * curve only, so the setup does not see it (it would warn that nothing is prescribed) */
    int slide = strcmp(fin_config_string(cfg, "enforce", "free_edge"), "slide") == 0;
    int edge_prescribed = fin_config_bool(cfg, "loads", "prescribed_free_edge");
    FIN_TRY(fin_setup_model(cfg, forward, c->forward_path, c->options.annulus_path,
                              slide && !edge_prescribed ? NULL : c->options.free_edge_path, &model, &setup));
    FIN_TRY(fin_setup_read_state(model, forward, c->forward_path));

    fin_enforcement_settings es = {
        .penalty = fin_config_real(cfg, "enforce", "penalty"),
        .penalty_scale = fin_config_real(cfg, "enforce", "penalty_scale"),
        .ramp = fin_config_bool(cfg, "enforce", "ramp"),
        .search_radius = fin_config_real(cfg, "enforce", "search_radius"),
        .tension = fin_config_bool(cfg, "enforce", "tension"),
        .gap_saturation = fin_config_real(cfg, "enforce", "gap_saturation"),
        .ramp_target = fin_config_bool(cfg, "enforce", "ramp_target"),
        .annulus_rows = (int)fin_config_int(cfg, "enforce", "annulus_rows"),
    };
    const char *match = fin_config_string(cfg, "enforce", "match_leaflets");
    es.match_leaflets = strcmp(match, "yes") == 0 ? 1 : strcmp(match, "no") == 0 ? 0 : -1;
    FIN_TRY(fin_enforcement_create(forward, model, c->target_path,
                                   fin_config_string(cfg, "enforce", "omit_regions"), &es, &enforcement));
    FIN_TRY(fin_model_add_hook(model, fin_enforcement_assemble, enforcement, 1));
    fin_model_set_hook_pairing(model, fin_enforcement_switches, fin_enforcement_freeze);
    double slide_scale = fin_config_real(cfg, "enforce", "free_edge_penalty_scale");
    if (slide && setup.free_edge_prescribed > 0) {
        FIN_TRY(fin_edge_slide_create(model, forward, enforcement->penalty, slide_scale, &edge_slide));
        fin_info("sliding free edge: %zu nodes held on the prescribed edge's curve (%zu segments), free "
                 "to move along it", edge_slide->n_nodes, edge_slide->n_segments);
    } else if (slide && c->options.free_edge_path) {
        FIN_TRY(fin_setup_read_free_edge(c->options.free_edge_path, forward, c->forward_path, &curve));
        FIN_TRY(fin_edge_slide_create_curve(model, forward, curve, enforcement->penalty, slide_scale,
                                            enforcement->ramp, &edge_slide));
        fin_info("free edge pulled onto the curve of %s: %zu nodes (%zu segments), free to move along it%s",
                 c->options.free_edge_path, edge_slide->n_nodes, edge_slide->n_segments,
                 enforcement->ramp ? ", the pull ramped in with the penalty" : "");
    } else if (slide)
        fin_warning("[enforce] free_edge = slide: the free edge is not prescribed ([loads] "
                    "prescribed_free_edge = no) and no --free-edge FILE gives its curve: nothing slides");
    if (edge_slide)
        FIN_TRY(fin_model_add_hook(model, fin_edge_slide_assemble, edge_slide, 0));
    model->hold_loads = 1;
    FIN_TRY(fin_model_finalize(model));

    size_t enforced_faces = 0;
    for (size_t f = 0; f < enforcement->n_faces; f++)
        enforced_faces += enforcement->active[f];
    fin_info("%zu nodes, %zu equations; %zu of %zu faces enforced; target %zu triangles; "
             "penalty %.4g MPa/mm (automatic E/h = %.4g MPa/mm)",
             model->n_nodes, model->n_eq, enforced_faces, enforcement->n_faces,
             enforcement->n_triangles, enforcement->penalty, enforcement->penalty_auto);
    if (enforcement->n_groups > 0)
        fin_info("leaflet matching: each face seeks its own leaflet's target triangles (%zu leaflets in the "
                 "target)", enforcement->n_groups);

    fin_newton_settings s;
    fin_setup_newton_settings(cfg, &s);
    fin_dynamic_settings dynamic, dynamic_pass;
    if (fin_setup_dynamic_settings(cfg, &dynamic)) {
        dynamic.end_time = fin_config_real(cfg, "enforce", "duration");
        dynamic.ramp_time = enforcement->ramp ? fin_config_real(cfg, "enforce", "ramp_time") : 0.0;
        if (!(dynamic.ramp_time > 0.0))
            dynamic.ramp_time = dynamic.dt_min; /* no ramp: full penalty from the first step */
        /* at rest with a0 = 0: the start is out of balance (the forward's contact forces
         * gone with [enforce] contact = no, or an augmentation's new multipliers), and
         * with the heavy damping of these runs (c dt = 10: 1e5/s x 0.1 ms, 1e4/s x 1 ms)
         * the consistent a0 would reverse the first step (dynamics.h) */
        dynamic.zero_initial_acceleration = 1;
        dynamic_pass = dynamic;
        dynamic_pass.ramp_time = dynamic.dt_min;
        /* an augmentation only re-settles the state after a multiplier update */
        dynamic_pass.end_time = 0.25 * dynamic.end_time;
        s.dynamic = &dynamic;
        fin_info("dynamic enforcement: %g ms, penalty ramped over %g ms", 1e3 * dynamic.end_time,
                 1e3 * dynamic.ramp_time);
    }
    int augmented = fin_config_bool(cfg, "enforce", "augmented");
    double al_tolerance = fin_config_real(cfg, "enforce", "al_tolerance");
    int max_augmentations = (int)fin_config_int(cfg, "enforce", "max_augmentations");

    /* before any solve: does the target lie within reach at all? (a query-only assembly) */
    FIN_TRY(fin_model_assemble(model, model->state, 1.0, NULL, 0, NULL, NULL));
    if (enforcement->hits == 0) {
        status = fin_error(FIN_ERR_INPUT,
                           "%s: no FE point found the target %s within the search radius %g mm: "
                           "is the target in the same frame (LPS/RAS) and near the forward result?",
                           c->forward_path, c->target_path, es.search_radius);
        goto cleanup;
    }

    /* penalty solve, the penalty ramped in over the pseudo-time */
    double t_pass = omp_get_wtime();
    char context[1200];
    snprintf(context, sizeof context, "%s: the penalty enforcement step", c->forward_path);
    s.failure_context = context; /* Newton's one message then says where */
    status = fin_newton_solve(model, &s, &result);
    if (status != FIN_OK)
        goto cleanup;
    json_array_append_new(passes, pass_json(0, enforcement, &result, 0.0, omp_get_wtime() - t_pass,
                                            "converged"));
    fin_newton_result sum; /* counters and timings of every solve of this stage */
    memset(&sum, 0, sizeof sum);
    add_solve_counts(&sum, &result);

    /* augmented-Lagrangian passes at the full penalty */
    int passes_done = 0, al_converged = !augmented;
    /* The passes go on while the median |gap| or the RMS gap falls by al_tolerance of
     * itself, and a pass that raised both is undone.  Either alone misjudges TC2: a
     * few rays switching to a far hit dominate the RMS (at 0.75 mm the first pass
     * took the largest gap from 0.019 to 0.52 mm while the median fell 16 %: judged
     * by the RMS the pass was undone and BLDM stayed at the penalty solution's 0.12
     * mm), and the median can pause for a pass (10 ms enforcement: 0.00417 ->
     * 0.00416 mm at pass 2, then 0.00345, 0.00281, ... while the RMS kept falling). */
    double last_change = 0.0, median_previous = 0.0, max_previous = 0.0;
    double rms_previous = fin_enforcement_gap_rms(enforcement);
    fin_enforcement_gap_stats(enforcement, &median_previous, &max_previous);
    const char *al_stop = augmented ? "max_augmentations reached" : "off";
    size_t n_points = 4 * enforcement->n_faces;
    saved_state = fin_malloc(6 * model->n_nodes * sizeof *saved_state);
    saved_alpha = fin_malloc(model->n_elements * sizeof *saved_alpha);
    saved_lambda = fin_malloc(n_points * sizeof *saved_lambda);
    if (!saved_state || !saved_alpha || !saved_lambda) {
        status = fin_error(FIN_ERR_MEMORY, "out of memory (augmentation state)");
        goto cleanup;
    }
    enforcement->ramp = 0;
    fin_newton_settings sa = s;
    sa.initial_step = 1.0; /* nothing ramps: one step, cut if it fails */
    sa.max_step = 1.0;
    /* an augmentation that needs tiny steps is not worth it: fail fast, damp, or stop
     * (the stability study saw 17 halvings x 25 iterations per failed pass) */
    sa.min_step = fmax(s.min_step, 0.05);
    if (s.dynamic)
        sa.dynamic = &dynamic_pass;
    for (int pass = 1; augmented && pass <= max_augmentations; pass++) {
        memcpy(saved_state, model->state, 6 * model->n_nodes * sizeof *saved_state);
        memcpy(saved_alpha, model->alpha, model->n_elements * sizeof *saved_alpha);
        for (size_t q = 0; q < n_points; q++)
            saved_lambda[q] = enforcement->points[q].lambda;
        double change = 0.0;
        fin_enforcement_augment(enforcement, &change);
        last_change = change;
        if (change <= al_tolerance) {
            /* the multipliers have settled: keep the last converged state */
            for (size_t q = 0; q < n_points; q++)
                enforcement->points[q].lambda = saved_lambda[q];
            al_converged = 1;
            al_stop = "multiplier change below al_tolerance";
            break;
        }
        int outcome = FIN_ERR_CONVERGENCE;
        double damping = 1.0;
        for (int attempt = 0; attempt <= MAX_DAMPING; attempt++) {
            t_pass = omp_get_wtime();
            fin_newton_result_free(&result);
            memset(&result, 0, sizeof result);
            fin_log_capture(1);
            outcome = fin_newton_solve(model, &sa, &result);
            fin_log_capture(0);
            add_solve_counts(&sum, &result);
            if (outcome == FIN_OK)
                break;
            /* back to the last converged state with half the multiplier update */
            damping *= 0.5;
            memcpy(model->state, saved_state, 6 * model->n_nodes * sizeof *saved_state);
            memcpy(model->alpha, saved_alpha, model->n_elements * sizeof *saved_alpha);
            for (size_t q = 0; q < n_points; q++) {
                fin_enforce_point *p = &enforcement->points[q];
                p->lambda = saved_lambda[q] + 0.5 * (p->lambda - saved_lambda[q]);
            }
            fin_warning("augmentation %d did not converge (%s): retrying with the update damped by %g",
                        pass, fin_last_error(), damping);
        }
        json_array_append_new(passes, pass_json(pass, enforcement, &result, change,
                                                omp_get_wtime() - t_pass,
                                                outcome == FIN_OK ? "converged" : "failed"));
        if (outcome != FIN_OK) {
            memcpy(model->state, saved_state, 6 * model->n_nodes * sizeof *saved_state);
            memcpy(model->alpha, saved_alpha, model->n_elements * sizeof *saved_alpha);
            for (size_t q = 0; q < n_points; q++)
                enforcement->points[q].lambda = saved_lambda[q];
            fin_warning("augmentation %d failed even damped: keeping the state of pass %d", pass,
                        pass - 1);
            al_stop = "augmentation failed to converge";
            break;
        }
        double median_now = 0.0, max_now = 0.0, rms_now = fin_enforcement_gap_rms(enforcement);
        fin_enforcement_gap_stats(enforcement, &median_now, &max_now);
        int median_falls = median_now <= median_previous * (1.0 - al_tolerance);
        int rms_falls = rms_now <= rms_previous * (1.0 - al_tolerance);
        if (!median_falls && !rms_falls) {
            int worse = median_now > median_previous && rms_now > rms_previous;
            if (worse) {
                /* this pass made the fit worse: undo it */
                memcpy(model->state, saved_state, 6 * model->n_nodes * sizeof *saved_state);
                memcpy(model->alpha, saved_alpha, model->n_elements * sizeof *saved_alpha);
                for (size_t q = 0; q < n_points; q++)
                    enforcement->points[q].lambda = saved_lambda[q];
            } else
                passes_done = pass;
            al_converged = 1;
            al_stop = "gap no longer falling";
            fin_progress("augmentation %d: |gap| median %.4g mm (was %.4g), RMS %.4g mm (was %.4g): no further "
                         "improvement%s", pass, median_now, median_previous, rms_now, rms_previous,
                         worse ? ", pass undone" : "");
            break;
        }
        rms_previous = rms_now;
        median_previous = median_now;
        passes_done = pass;
        fin_progress("augmentation %d: multiplier change %.3g, |gap| median %.4g mm, max %.4g mm",
                     pass, change, median_now, max_now);
    }
    /* fields at the final state (one assembly without tangent) */
    FIN_TRY(fin_model_assemble(model, model->state, 1.0, NULL, 0, NULL, NULL));

    FIN_TRY(fin_mesh_copy(forward, &out));
    FIN_TRY(fin_setup_write_state(out, model));
    gap = fin_malloc(model->n_nodes * sizeof *gap);
    traction = fin_malloc(model->n_nodes * sizeof *traction);
    omitted = fin_malloc(model->n_nodes * sizeof *omitted);
    if (!gap || !traction || !omitted) {
        status = fin_error(FIN_ERR_MEMORY, "out of memory (enforcement fields)");
        goto cleanup;
    }
    FIN_TRY(fin_enforcement_node_fields(enforcement, model, gap, traction, omitted));
    fin_array *a = NULL;
    FIN_TRY(fin_mesh_add_point_array(out, "enforce_gap", FIN_ARRAY_REAL, 1, &a));
    memcpy(a->reals, gap, model->n_nodes * sizeof *gap);
    FIN_TRY(fin_mesh_add_point_array(out, "enforce_traction", FIN_ARRAY_REAL, 1, &a));
    memcpy(a->reals, traction, model->n_nodes * sizeof *traction);
    FIN_TRY(fin_mesh_add_point_array(out, "enforce_omitted", FIN_ARRAY_INT, 1, &a));
    memcpy(a->ints, omitted, model->n_nodes * sizeof *omitted);

    double median = 0.0, maximum = 0.0;
    fin_enforcement_gap_stats(enforcement, &median, &maximum);
    meta = json_object();
    /* the totals over all solves; the energy balance is the last solve's (its steps) */
    fin_newton_result totals_result = result;
    totals_result.total_iterations = sum.total_iterations;
    totals_result.seconds_total = sum.seconds_total;
    totals_result.failed_attempts = sum.failed_attempts;
    totals_result.assemblies = sum.assemblies;
    totals_result.seconds_assembly = sum.seconds_assembly;
    totals_result.contact_augmentations = sum.contact_augmentations;
    totals_result.contact_unsettled = sum.contact_unsettled;
    totals_result.contact_freezes = sum.contact_freezes;
    totals_result.predictor_fallbacks = sum.predictor_fallbacks;
    totals_result.solver = sum.solver;
    json_t *totals = fin_setup_totals_json(&totals_result, model);
    json_object_set_new(totals, "wall_time", json_real(omp_get_wtime() - t_begin));
    json_object_set_new(totals, "steps", json_integer((json_int_t)sum.n_steps));
    json_object_set_new(totals, "augmentations", json_integer(passes_done));
    json_object_set_new(totals, "time_enforcement_search", json_real(enforcement->seconds_search));
    json_object_set_new(meta, "settings", fin_config_to_json(cfg));
    json_object_set_new(meta, "forward", json_string(c->forward_path));
    json_object_set_new(meta, "target", json_string(c->target_path));
    json_object_set_new(meta, "penalty", json_real(enforcement->penalty));
    json_object_set_new(meta, "penalty_automatic", json_real(enforcement->penalty_auto));
    json_object_set_new(meta, "faces_enforced", json_integer((json_int_t)enforced_faces));
    json_object_set_new(meta, "leaflets_matched", json_integer((json_int_t)enforcement->n_groups));
    json_object_set_new(meta, "points_without_hit", json_integer(enforcement->misses));
    json_object_set_new(meta, "gap_median_abs", json_real(median));
    json_object_set_new(meta, "gap_max_abs", json_real(maximum));
    json_object_set_new(meta, "al_converged", json_boolean(al_converged));
    json_object_set_new(meta, "al_last_change", json_real(last_change));
    json_object_set_new(meta, "al_stop", json_string(al_stop));
    json_object_set_new(meta, "gap_rms", json_real(fin_enforcement_gap_rms(enforcement)));
    if (edge_slide) {
        double d_median = 0.0, d_max = 0.0, moved_median = 0.0, moved_max = 0.0;
        fin_edge_slide_stats(edge_slide, model, model->state, &d_median, &d_max, &moved_median, &moved_max);
        json_t *fe = json_object();
        json_object_set_new(fe, "mode", json_string(setup.free_edge_prescribed > 0
                                                        ? "released from the prescribed places"
                                                        : "pulled onto the curve (CEF run)"));
        json_object_set_new(fe, "nodes", json_integer((json_int_t)edge_slide->n_nodes));
        json_object_set_new(fe, "distance_to_curve_median", json_real(d_median));
        json_object_set_new(fe, "distance_to_curve_max", json_real(d_max));
        json_object_set_new(fe, "moved_median", json_real(moved_median));
        json_object_set_new(fe, "moved_max", json_real(moved_max));
        json_object_set_new(meta, "free_edge_slide", fe);
        fin_info("sliding free edge: moved median %.4g mm (max %.4g) from the %s, %.3g mm (max "
                 "%.3g) from the curve", moved_median, moved_max,
                 setup.free_edge_prescribed > 0 ? "prescribed places" : "forward result", d_median, d_max);
    }
    json_object_set_new(meta, "augmentation_history", passes);
    passes = NULL;
    json_object_set_new(meta, "totals", totals);
    FIN_TRY(fin_mesh_set_metadata(out, "enforce", meta));
    meta = NULL;
    FIN_TRY(fin_setup_check_finite(out));
    FIN_TRY(fin_mesh_write(out, c->options.output_path, FIN_SPACE_LPS));
    /* a target that misses part of the leaflet is normal (segmentations); most of the
     * points without one is a forward result too far from the target (TC2 with a
     * 9.65 N CEF: 1668 of 2000, BLDM 4 mm after a "converged" enforcement) */
    if (enforcement->misses > 0 && 2 * enforcement->misses > 4 * (long)enforced_faces)
        fin_warning("%ld of %ld enforced Gauss points (%.0f %%) found no target within %g mm: the result is "
                    "not held to the target there (a forward run farther from the target than [enforce] "
                    "search_radius, or a target that misses most of the leaflets)",
                    enforcement->misses, 4 * (long)enforced_faces,
                    100.0 * (double)enforcement->misses / (4.0 * (double)enforced_faces), es.search_radius);
    else if (enforcement->misses > 0)
        fin_info("%ld enforced Gauss points found no target within %g mm (no traction there)",
                 enforcement->misses, es.search_radius);
    fin_info("enforced: |gap| median %.4g mm, max %.4g mm; %d augmentations%s; %ld iterations, %.3f s",
             median, maximum, passes_done,
             augmented ? (al_converged ? " (converged)" : " (tolerance not reached)") : "",
             sum.total_iterations, omp_get_wtime() - t_begin);
cleanup:
    json_decref(passes);
    json_decref(meta);
    fin_free(saved_state);
    fin_free(saved_alpha);
    fin_free(saved_lambda);
    fin_free(gap);
    fin_free(traction);
    fin_free(omitted);
    fin_newton_result_free(&result);
    fin_enforcement_destroy(&enforcement);
    fin_edge_slide_destroy(&edge_slide);
    fin_free(curve);
    fin_model_destroy(&model);
    fin_mesh_destroy(&out);
    fin_mesh_destroy(&forward);
    fin_config_destroy(&cfg);
    return status;
}

int main(int argc, char **argv)
{
    enforce_ctrl c;
    memset(&c, 0, sizeof c);
    fin_log_init(PROGRAM);
    /* every Newton iteration allocates and frees the factorization's workspace:
     * keeping it in the heap made a TC2 UMFPACK factorization 4x faster (0.047 s ->
     * 0.011 s CPU, 125000 -> 5000 page faults for 40 of them) */
    fin_alloc_keep_freed_memory((size_t)1 << 30);
    int status = parse(argc, argv, &c);
    if (c.help) {
        usage(stdout);
        return 0;
    }
    if (status != FIN_OK) {
        usage(stderr);
        return 2;
    }
    fin_log_set_verbosity(c.verbosity);
    return fin_cli_exit_code(run(&c));
}
