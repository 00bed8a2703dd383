/* report.c: finesse-report, the table and plots over many runs (issue 9).
 *
 * Reads the summary.json of each run (pipeline/summary: bldm, strain_error,
 * wall_s, status, settings, study) and writes into OUT_DIR:
 *   report.csv          one row per run: case, status, the swept parameter, BLDM
 *                       median [q25, q75] overall and in the belly, strain error
 *                       (median |dE1|, fraction within 0.03), wall times (mm, s), the
 *                       enforcement's augmentations and whether they converged
 *   error_vs_time.png   BLDM median against the FINESSE run time (wall time of
 *                       forward + enforce: what a user pays; the synthetic truth
 *                       and target are left out; the chain's total when those are
 *                       missing), one point per run (labelled with summary.study.label
 *                       when a study gave one), one series per case, Pareto front
 *                       (smaller both) marked; logarithmic axes when the values
 *                       span more than a factor 10
 *   strain_vs_time.png  the same for the strain error median |dE1|
 *   study.png           with --param: BLDM median with its IQR band against the
 *                       parameter, one line per case (the paper's Figures 2-5);
 *                       logarithmic BLDM axis when the medians span more than a
 *                       factor 10; --param-ticks names the values of a discrete study
 *   study_strain.png    with --param: strain error median against the parameter
 * Runs are grouped into series by summary.group (set by pipeline/study: the case a
 * variant came from), else by summary.case.  The parameter of a run is summary.study.<NAME> when present (what a study
 * recorded, e.g. the target noise), else summary.settings["<NAME>"] (the FINESSE
 * run's resolved setting, internal units), else the row is kept without a value.
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#include <jansson.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "fileio.h"
#include "log.h"
#include "plot.h"

#define PROGRAM "finesse-report"

static void usage(FILE *f)
{
    fprintf(f,
            "usage: " PROGRAM " SUMMARY.json|RUN_DIR... -o OUT_DIR [--param NAME] [--param-label TEXT]\n"
            "                      [--param-scale FACTOR] [--param-ticks V=TEXT;...] [--title TEXT]\n"
            "                      [--log-x] [-v] [-q] [-h]\n"
            "\n"
            "Gather the summary.json of many runs into OUT_DIR/report.csv and plots:\n"
            "error_vs_time.png and strain_vs_time.png (error against wall time, one point\n"
            "per run, Pareto front marked) and, with --param, study.png and study_strain.png\n"
            "(BLDM median with its IQR band, and strain error, against the parameter).\n"
            "  SUMMARY.json     a run's summary (pipeline/summary), or a folder holding one\n"
            "  -o OUT_DIR       output folder (created if missing)\n"
            "  --param NAME     swept parameter: summary.study.NAME, else the setting NAME\n"
            "                   (e.g. enforce.penalty, mesh.element_size) in internal units\n"
            "  --param-label T  axis label of the parameter (default NAME)\n"
            "  --param-scale F  multiply the parameter by F for the plots (e.g. 1000: MPa->kPa)\n"
            "  --param-ticks T  parameter ticks with names, e.g. \"0=whole;1=commissures omitted\"\n"
            "  --title TEXT     title prefix of the plots\n"
            "  --log-x          logarithmic parameter axis\n"
            "  -v, --verbose    more detail    -q, --quiet  errors only    -h, --help  this text\n"
            "Exit status: 0 done, 1 failure, 2 usage.\n");
}

typedef struct run_row {
    char *path, *name, *kind, *status, *enforce, *reason, *label;
    double param;
    double bldm_med, bldm_q25, bldm_q75, belly_bldm_med;
    double err_med, err_within, belly_err_med;
    double wall_total, wall_forward, wall_enforce, wall_metrics;
    double wall_finesse; /* forward + enforce, else the total (s) */
    double augmentations, al_converged; /* enforcement outcome: count, 1/0 (NAN: none) */
} run_row;

typedef struct report_ctrl {
    const char **inputs;
    int n_inputs;
    const char *out_dir, *param, *param_label, *param_ticks, *title;
    double param_scale;
    int log_x, verbosity;
} report_ctrl;

static int parse_args(int argc, char **argv, report_ctrl *c)
{
    c->inputs = fin_calloc((size_t)argc, sizeof *c->inputs);
    if (!c->inputs)
        return fin_error(FIN_ERR_MEMORY, "out of memory for the arguments");
    c->param_scale = 1.0;
    for (int i = 1; i < argc; ++i) {
        const char *a = argv[i];
        int has = i + 1 < argc;
        if (!strcmp(a, "-h") || !strcmp(a, "--help")) {
            usage(stdout);
            exit(0);
        } else if (!strcmp(a, "-v") || !strcmp(a, "--verbose")) {
            c->verbosity = FIN_VERBOSE;
        } else if (!strcmp(a, "-q") || !strcmp(a, "--quiet")) {
            c->verbosity = FIN_QUIET;
        } else if (!strcmp(a, "--log-x")) {
            c->log_x = 1;
        } else if ((!strcmp(a, "-o") || !strcmp(a, "--output")) && has) {
            c->out_dir = argv[++i];
        } else if (!strcmp(a, "--param") && has) {
            c->param = argv[++i];
        } else if (!strcmp(a, "--param-ticks") && has) {
            c->param_ticks = argv[++i];
        } else if (!strcmp(a, "--param-label") && has) {
            c->param_label = argv[++i];
        } else if (!strcmp(a, "--title") && has) {
            c->title = argv[++i];
        } else if (!strcmp(a, "--param-scale") && has) {
            char *end = NULL;
            c->param_scale = strtod(argv[++i], &end);
            if (!end || *end || !isfinite(c->param_scale) || c->param_scale == 0.0)
                return fin_error(FIN_ERR_USAGE, "--param-scale '%s': not a non-zero number", argv[i]);
        } else if (a[0] == '-' && a[1]) {
            return fin_error(FIN_ERR_USAGE, "unknown or incomplete option '%s' (see --help)", a);
        } else {
            c->inputs[c->n_inputs++] = a;
        }
    }
    if (!c->out_dir)
        return fin_error(FIN_ERR_USAGE, "-o OUT_DIR is required (see --help)");
    if (c->n_inputs == 0)
        return fin_error(FIN_ERR_USAGE, "no summary.json given (see --help)");
    return FIN_OK;
}

/* Number at a dotted path in a JSON object ("bldm.median"); NAN when absent or null. */
static double num_at(const json_t *root, const char *path)
{
    const json_t *node = root;
    char key[256];
    const char *p = path;
    while (node && *p) {
        /* A key may hold dots itself ("within_0.03"): the rest as one key first. */
        const json_t *whole = json_is_object(node) ? json_object_get(node, p) : NULL;
        if (whole) {
            node = whole;
            break;
        }
        const char *dot = strchr(p, '.');
        size_t len = dot ? (size_t)(dot - p) : strlen(p);
        if (len >= sizeof key)
            return (double)NAN;
        memcpy(key, p, len);
        key[len] = 0;
        node = json_is_object(node) ? json_object_get(node, key) : NULL;
        p = dot ? dot + 1 : p + len;
    }
    if (node && json_is_number(node))
        return json_number_value(node);
    return (double)NAN;
}

static char *str_of(const json_t *root, const char *key, const char *fallback)
{
    const json_t *v = json_object_get(root, key);
    return fin_strdup(json_is_string(v) ? json_string_value(v) : fallback);
}

/* The parameter of a run: study.NAME, else settings["NAME"] (numbers and booleans). */
static double param_of(const json_t *root, const char *name)
{
    if (!name)
        return (double)NAN;
    const json_t *study = json_object_get(root, "study");
    const json_t *v = json_is_object(study) ? json_object_get(study, name) : NULL;
    if (!v) {
        const json_t *settings = json_object_get(root, "settings");
        v = json_is_object(settings) ? json_object_get(settings, name) : NULL;
    }
    if (json_is_number(v))
        return json_number_value(v);
    if (json_is_boolean(v))
        return json_is_true(v) ? 1.0 : 0.0;
    return (double)NAN;
}

static int read_row(const char *input, const report_ctrl *c, run_row *row)
{
    int status = FIN_OK;
    char *path = NULL;
    json_t *root = NULL;
    struct stat st;
    size_t len = strlen(input);
    if (stat(input, &st) == 0 && S_ISDIR(st.st_mode)) {
        path = fin_malloc(len + 16);
        if (path)
            snprintf(path, len + 16, "%s/summary.json", input);
    } else {
        path = fin_strdup(input);
    }
    if (!path)
        return fin_error(FIN_ERR_MEMORY, "out of memory for a file name");
    json_error_t err;
    root = json_load_file(path, 0, &err);
    if (!root) {
        status = fin_error(FIN_ERR_FORMAT, "%s:%d: %s", path, err.line, err.text);
        goto cleanup;
    }
    if (!json_is_object(root)) {
        status = fin_error(FIN_ERR_FORMAT, "%s: not a JSON object (a summary.json is expected)", path);
        goto cleanup;
    }
    row->path = path;
    path = NULL;
    /* Runs are grouped (one series per group) by "group" (pipeline/study: the case a
     * variant came from), else by case. */
    row->name = json_is_string(json_object_get(root, "group")) ? str_of(root, "group", "?")
                                                                : str_of(root, "case", "?");
    row->kind = str_of(root, "kind", "?");
    row->status = str_of(root, "status", "?");
    row->enforce = str_of(root, "enforce", "?");
    row->reason = str_of(root, "reason", "");
    const json_t *study = json_object_get(root, "study");
    const json_t *label = json_is_object(study) ? json_object_get(study, "label") : NULL;
    row->label = fin_strdup(json_is_string(label) ? json_string_value(label) : "");
    if (!row->name || !row->kind || !row->status || !row->enforce || !row->reason || !row->label) {
        status = fin_error(FIN_ERR_MEMORY, "out of memory reading %s", row->path);
        goto cleanup;
    }
    row->param = param_of(root, c->param) * c->param_scale;
    row->bldm_med = num_at(root, "bldm.median");
    row->bldm_q25 = num_at(root, "bldm.q25");
    row->bldm_q75 = num_at(root, "bldm.q75");
    row->belly_bldm_med = num_at(root, "bldm.regions.belly.median");
    row->err_med = num_at(root, "strain_error.median_abs");
    row->err_within = num_at(root, "strain_error.within_0.03");
    row->belly_err_med = num_at(root, "strain_error.regions.belly.median_abs");
    row->wall_total = num_at(root, "wall_s.total");
    row->wall_forward = num_at(root, "wall_s.forward");
    row->wall_enforce = num_at(root, "wall_s.enforce");
    row->wall_metrics = num_at(root, "wall_s.bldm") + num_at(root, "wall_s.strain");
    row->augmentations = num_at(root, "enforcement.augmentations");
    const json_t *enf = json_object_get(root, "enforcement");
    const json_t *conv = json_is_object(enf) ? json_object_get(enf, "al_converged") : NULL;
    row->al_converged = json_is_boolean(conv) ? (json_is_true(conv) ? 1.0 : 0.0) : (double)NAN;
    row->wall_finesse = isfinite(row->wall_forward)
                            ? row->wall_forward + (isfinite(row->wall_enforce) ? row->wall_enforce : 0.0)
                            : row->wall_total;
cleanup:
    fin_free(path);
    json_decref(root);
    return status;
}

static void row_free(run_row *r)
{
    fin_free(r->path);
    fin_free(r->name);
    fin_free(r->kind);
    fin_free(r->status);
    fin_free(r->enforce);
    fin_free(r->reason);
    fin_free(r->label);
}

/* A CSV number: empty when not finite (no NaN in files). */
static void csv_num(FILE *f, double v)
{
    if (isfinite(v))
        fprintf(f, ",%.9g", v);
    else
        fputs(",", f);
}

/* A CSV text field, quoted when needed (RFC 4180). */
static void csv_text(FILE *f, const char *s, int first)
{
    if (!first)
        fputc(',', f);
    if (!strpbrk(s, ",\"\n\r")) {
        fputs(s, f);
        return;
    }
    fputc('"', f);
    for (; *s; ++s) {
        if (*s == '"')
            fputc('"', f);
        fputc(*s == '\n' || *s == '\r' ? ' ' : *s, f);
    }
    fputc('"', f);
}

static char *join(const char *dir, const char *name)
{
    size_t n = strlen(dir) + strlen(name) + 2;
    char *p = fin_malloc(n);
    if (p)
        snprintf(p, n, "%s/%s", dir, name);
    return p;
}

static int write_csv(const char *dir, const report_ctrl *c, const run_row *rows, int n)
{
    int status = FIN_OK;
    fin_atomic_file f = {0};
    char *path = join(dir, "report.csv");
    if (!path)
        return fin_error(FIN_ERR_MEMORY, "out of memory for a file name");
    FIN_TRY(fin_atomic_open(path, &f));
    fprintf(f.stream, "run,case,kind,status,enforce,label,param,bldm_median_mm,bldm_q25_mm,bldm_q75_mm,"
                      "belly_bldm_median_mm,strain_error_median_abs,strain_within_0.03,"
                      "belly_strain_error_median_abs,wall_total_s,wall_forward_s,wall_enforce_s,"
                      "wall_metrics_s,wall_finesse_s,augmentations,al_converged,reason\n");
    for (int i = 0; i < n; ++i) {
        const run_row *r = &rows[i];
        csv_text(f.stream, r->path, 1);
        csv_text(f.stream, r->name, 0);
        csv_text(f.stream, r->kind, 0);
        csv_text(f.stream, r->status, 0);
        csv_text(f.stream, r->enforce, 0);
        csv_text(f.stream, r->label, 0);
        const double v[] = {r->param,          r->bldm_med,     r->bldm_q25,     r->bldm_q75,
                            r->belly_bldm_med, r->err_med,      r->err_within,   r->belly_err_med,
                            r->wall_total,     r->wall_forward, r->wall_enforce, r->wall_metrics,
                            r->wall_finesse,   r->augmentations, r->al_converged};
        for (size_t k = 0; k < sizeof v / sizeof v[0]; ++k)
            csv_num(f.stream, v[k]);
        csv_text(f.stream, r->reason, 0);
        fputc('\n', f.stream);
    }
    (void)c;
    FIN_TRY(fin_atomic_commit(&f));
    fin_info("wrote %s (%d runs)", path, n);
cleanup:
    if (status != FIN_OK)
        fin_atomic_abort(&f);
    fin_free(path);
    return status;
}

/* Distinct case names, in first-seen order. */
static int case_names(const run_row *rows, int n, const char **names)
{
    int m = 0;
    for (int i = 0; i < n; ++i) {
        int seen = 0;
        for (int k = 0; k < m && !seen; ++k)
            seen = !strcmp(names[k], rows[i].name);
        if (!seen)
            names[m++] = rows[i].name;
    }
    return m;
}

enum { Y_BLDM = 0, Y_STRAIN = 1 };

/* Error against wall time, one scatter per case with its Pareto front. */
static int plot_vs_time(const char *dir, const report_ctrl *c, const run_row *rows, int n, int which,
                        const char **names, int n_names)
{
    int status = FIN_OK;
    fin_plot *plot = NULL;
    double *x = fin_malloc((size_t)n * sizeof *x), *y = fin_malloc((size_t)n * sizeof *y);
    const char **labels = fin_calloc((size_t)n, sizeof *labels);
    char *path = join(dir, which == Y_BLDM ? "error_vs_time.png" : "strain_vs_time.png");
    char title[512];
    if (!x || !y || !labels || !path) {
        status = fin_error(FIN_ERR_MEMORY, "out of memory for a plot");
        goto cleanup;
    }
    FIN_TRY(fin_plot_create(1200, 800, &plot));
    snprintf(title, sizeof title, "%s%s%s against run time (Pareto front ringed)",
             c->title ? c->title : "", c->title ? ": " : "",
             which == Y_BLDM ? "BLDM median" : "strain error median |dE1|");
    FIN_TRY(fin_plot_set_title(plot, title));
    /* Logarithmic axes where the values span more than a factor 10. */
    double span[2][2] = {{INFINITY, 0.0}, {INFINITY, 0.0}};
    for (int i = 0; i < n; ++i) {
        double v = which == Y_BLDM ? rows[i].bldm_med : rows[i].err_med;
        if (strcmp(rows[i].status, "ok") || !(v > 0.0) || !isfinite(v) || !(rows[i].wall_finesse > 0.0))
            continue;
        span[0][0] = fmin(span[0][0], rows[i].wall_finesse);
        span[0][1] = fmax(span[0][1], rows[i].wall_finesse);
        span[1][0] = fmin(span[1][0], v);
        span[1][1] = fmax(span[1][1], v);
    }
    FIN_TRY(fin_plot_set_axis(plot, FIN_PLOT_X, "FINESSE run time: forward + enforce, wall (s)",
                              span[0][1] > 10.0 * span[0][0]));
    FIN_TRY(fin_plot_set_axis(plot, FIN_PLOT_Y,
                              which == Y_BLDM ? "BLDM median (mm)" : "median |E1 - E1 truth|",
                              span[1][1] > 10.0 * span[1][0]));
    int drawn = 0;
    for (int k = 0; k < n_names; ++k) {
        size_t m = 0;
        for (int i = 0; i < n; ++i) {
            if (strcmp(rows[i].name, names[k]) || strcmp(rows[i].status, "ok"))
                continue;
            double v = which == Y_BLDM ? rows[i].bldm_med : rows[i].err_med;
            if (!isfinite(v) || !(rows[i].wall_finesse > 0.0))
                continue;
            x[m] = rows[i].wall_finesse;
            y[m] = v;
            labels[m] = rows[i].label[0] ? rows[i].label : NULL;
            ++m;
        }
        if (m == 0)
            continue;
        FIN_TRY(fin_plot_add_scatter_labeled(plot, names[k], m, x, y, labels, 1));
        drawn += (int)m;
    }
    if (drawn == 0) {
        fin_verbose("%s: no run with a value: not drawn", path);
        goto cleanup;
    }
    FIN_TRY(fin_plot_write_png(plot, path));
    fin_info("wrote %s", path);
cleanup:
    fin_plot_destroy(&plot);
    fin_free(x);
    fin_free(y);
    fin_free(labels);
    fin_free(path);
    return status;
}

/* Named ticks "V=TEXT;V=TEXT..." of --param-ticks onto the x axis. */
static int set_param_ticks(fin_plot *plot, const char *spec)
{
    int status = FIN_OK;
    double values[64];
    char *copy = fin_strdup(spec), *texts[64];
    size_t n = 0;
    if (!copy)
        return fin_error(FIN_ERR_MEMORY, "out of memory for --param-ticks");
    for (char *item = strtok(copy, ";"); item; item = strtok(NULL, ";")) {
        char *eq = strchr(item, '='), *end = NULL;
        if (eq)
            *eq = 0;
        if (n == 64 || !eq || (values[n] = strtod(item, &end), !end || end == item || *end) ||
            !isfinite(values[n]))
            FIN_TRY(fin_error(FIN_ERR_USAGE, "--param-ticks '%s': expected VALUE=TEXT;... (at most 64)", spec));
        texts[n++] = eq + 1;
    }
    FIN_TRY(fin_plot_set_ticks(plot, FIN_PLOT_X, n, values, (const char *const *)texts));
cleanup:
    fin_free(copy);
    return status;
}

/* Study plot: value (with IQR band for BLDM) against the parameter, one line per case. */
static int plot_study(const char *dir, const report_ctrl *c, const run_row *rows, int n, int which,
                      const char **names, int n_names)
{
    int status = FIN_OK;
    fin_plot *plot = NULL;
    size_t bytes = (size_t)n * sizeof(double);
    double *x = fin_malloc(bytes), *y = fin_malloc(bytes), *lo = fin_malloc(bytes),
           *hi = fin_malloc(bytes);
    char *path = join(dir, which == Y_BLDM ? "study.png" : "study_strain.png");
    char title[512];
    if (!x || !y || !lo || !hi || !path) {
        status = fin_error(FIN_ERR_MEMORY, "out of memory for a plot");
        goto cleanup;
    }
    const char *label = c->param_label ? c->param_label : c->param;
    FIN_TRY(fin_plot_create(1200, 800, &plot));
    snprintf(title, sizeof title, "%s%s%s against %s", c->title ? c->title : "",
             c->title ? ": " : "",
             which == Y_BLDM ? "BLDM median [IQR band]" : "strain error median |dE1|", label);
    FIN_TRY(fin_plot_set_title(plot, title));
    FIN_TRY(fin_plot_set_axis(plot, FIN_PLOT_X, label, c->log_x));
    if (c->param_ticks)
        FIN_TRY(set_param_ticks(plot, c->param_ticks));
    /* Logarithmic value axis where the medians span more than a factor 10. */
    double vmin = INFINITY, vmax = 0.0;
    for (int i = 0; i < n; ++i) {
        double v = which == Y_BLDM ? rows[i].bldm_med : rows[i].err_med;
        if (!strcmp(rows[i].status, "ok") && isfinite(rows[i].param) && isfinite(v) && v > 0.0) {
            vmin = fmin(vmin, v);
            vmax = fmax(vmax, v);
        }
    }
    FIN_TRY(fin_plot_set_axis(plot, FIN_PLOT_Y,
                              which == Y_BLDM ? "BLDM median [IQR] (mm)" : "median |E1 - E1 truth|",
                              vmax > 10.0 * vmin));
    int drawn = 0;
    for (int k = 0; k < n_names; ++k) {
        size_t m = 0;
        for (int i = 0; i < n; ++i) {
            const run_row *r = &rows[i];
            if (strcmp(r->name, names[k]) || strcmp(r->status, "ok") || !isfinite(r->param))
                continue;
            double v = which == Y_BLDM ? r->bldm_med : r->err_med;
            if (!isfinite(v))
                continue;
            x[m] = r->param;
            y[m] = v;
            lo[m] = which == Y_BLDM ? r->bldm_q25 : v;
            hi[m] = which == Y_BLDM ? r->bldm_q75 : v;
            ++m;
        }
        if (m == 0)
            continue;
        FIN_TRY(fin_plot_add_line(plot, names[k], m, x, y, which == Y_BLDM ? lo : NULL,
                                  which == Y_BLDM ? hi : NULL));
        drawn += (int)m;
    }
    if (drawn == 0) {
        fin_warning("%s: no successful run has the parameter %s: not drawn", path, c->param);
        goto cleanup;
    }
    FIN_TRY(fin_plot_write_png(plot, path));
    fin_info("wrote %s", path);
cleanup:
    fin_plot_destroy(&plot);
    fin_free(x);
    fin_free(y);
    fin_free(lo);
    fin_free(hi);
    fin_free(path);
    return status;
}

int main(int argc, char **argv)
{
    report_ctrl c = {0};
    run_row *rows = NULL;
    const char **names = NULL;
    int n = 0, status = FIN_OK;
    c.verbosity = FIN_NORMAL;
    fin_log_init(PROGRAM);
    status = parse_args(argc, argv, &c);
    fin_log_set_verbosity(c.verbosity);
    if (status != FIN_OK) {
        fin_free(c.inputs);
        return 2;
    }
    rows = fin_calloc((size_t)c.n_inputs, sizeof *rows);
    names = fin_calloc((size_t)c.n_inputs, sizeof *names);
    if (!rows || !names) {
        status = fin_error(FIN_ERR_MEMORY, "out of memory for %d runs", c.n_inputs);
        goto cleanup;
    }
    for (int i = 0; i < c.n_inputs; ++i) {
        FIN_TRY(read_row(c.inputs[i], &c, &rows[n]));
        ++n;
    }
    if (mkdir(c.out_dir, 0777) != 0) {
        struct stat st;
        if (stat(c.out_dir, &st) != 0 || !S_ISDIR(st.st_mode))
            FIN_TRY(fin_error(FIN_ERR_IO, "%s: cannot create the output folder", c.out_dir));
    }
    FIN_TRY(write_csv(c.out_dir, &c, rows, n));
    int n_names = case_names(rows, n, names);
    FIN_TRY(plot_vs_time(c.out_dir, &c, rows, n, Y_BLDM, names, n_names));
    FIN_TRY(plot_vs_time(c.out_dir, &c, rows, n, Y_STRAIN, names, n_names));
    if (c.param) {
        FIN_TRY(plot_study(c.out_dir, &c, rows, n, Y_BLDM, names, n_names));
        FIN_TRY(plot_study(c.out_dir, &c, rows, n, Y_STRAIN, names, n_names));
    }
cleanup:
    for (int i = 0; i < n; ++i)
        row_free(&rows[i]);
    fin_free(rows);
    fin_free(names);
    fin_free(c.inputs);
    return status == FIN_OK ? 0 : 1;
}
