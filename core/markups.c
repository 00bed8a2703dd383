/* markups.c: 3D Slicer Markups JSON (.mrk.json) curves and point lists (see markups.h).
 *
 * File layout (Slicer markups schema v1.0.x):
 *     { "@schema": "...markups-schema-v1.0.3.json#",
 *       "markups": [ { "type": "ClosedCurve" | "Curve" | "Fiducial" | "PointList",
 *                      "name": "...", "coordinateSystem": "LPS" | "RAS",
 *                      "coordinateUnits": "mm" | "um",
 *                      "controlPoints": [ { "id": "1", "label": "A-1",
 *                                           "position": [x, y, z],
 *                                           "positionStatus": "defined" }, ... ] } ] }
 * Reading: the file is parsed by jansson (a syntax error is reported with its
 * line and column); positions are unpacked with "F", so 0 and 0.0 both read
 * as reals (Slicer writes an exact zero as the integer 0).  Control points
 * whose positionStatus is present and not "defined" (Slicer's "undefined",
 * "preview") are skipped; a point without positionStatus (files from Slicer
 * before 4.13) counts as defined.  RAS coordinates become LPS by negating x
 * and y; um become mm (factor 1e-3).  Curves need at least 3 defined points.
 * Errors name the file, the markup and the control point; control points
 * are numbered from 1, in file order, as Slicer numbers their ids.
 *
 * Writing: what Slicer 5 writes for a markup, reduced to the fields it
 * needs: schema URL, type (point lists as "Fiducial"), name, LPS, mm, and
 * controlPoints with id, label, position (17 significant digits, so that the
 * doubles survive the round trip) and positionStatus "defined"; atomically.
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#include "markups.h"

#include "fileio.h"
#include "log.h"

#include <errno.h>
#include <jansson.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#define MARKUPS_SCHEMA \
    "https://raw.githubusercontent.com/slicer/slicer/master/Modules/Loadable/Markups/Resources/Schema/markups-schema-v1.0.3.json#"

void fin_markup_destroy(fin_markup **markup)
{
    if (!markup || !*markup)
        return;
    fin_markup *m = *markup;
    if (m->labels)
        for (size_t i = 0; i < m->n_points; i++)
            fin_free(m->labels[i]);
    fin_free(m->labels);
    fin_free(m->points);
    fin_free(m->name);
    fin_free(m);
    *markup = NULL;
}

/** A new markup with room for @p n points (labels set to NULL). */
static int markup_allocate(enum fin_markup_type type, const char *name, size_t n, fin_markup **out)
{
    *out = NULL;
    if (n > SIZE_MAX / 3 / sizeof(double))
        return fin_error(FIN_ERR_MEMORY, "out of memory for a markup of %zu points", n);
    fin_markup *m = fin_calloc(1, sizeof *m);
    if (!m)
        return fin_error(FIN_ERR_MEMORY, "out of memory for a markup");
    m->type = type;
    m->name = fin_strdup(name ? name : "");
    m->points = fin_calloc(3 * (n ? n : 1), sizeof *m->points);
    m->labels = fin_calloc(n ? n : 1, sizeof *m->labels);
    memcpy(m->input_space, "LPS", 4);
    if (!m->name || !m->points || !m->labels) {
        fin_markup_destroy(&m);
        return fin_error(FIN_ERR_MEMORY, "out of memory for a markup of %zu points", n);
    }
    *out = m;
    return FIN_OK;
}

int fin_markup_create(enum fin_markup_type type, const char *name, size_t n, const double *points,
                      const char *const *labels, fin_markup **out)
{
    fin_markup *m = NULL;
    FIN_CALL(markup_allocate(type, name, n, &m));
    if (n)
        memcpy(m->points, points, 3 * n * sizeof *points);
    for (size_t i = 0; i < n; i++) {
        m->labels[i] = fin_strdup(labels && labels[i] ? labels[i] : "");
        m->n_points = i + 1; /* so that destroy frees the labels made so far */
        if (!m->labels[i]) {
            fin_markup_destroy(&m);
            return fin_error(FIN_ERR_MEMORY, "out of memory for markup labels");
        }
    }
    m->n_points = n;
    *out = m;
    return FIN_OK;
}

/** Map a Slicer markup type name to ours. */
static int parse_type(const char *text, enum fin_markup_type *type)
{
    if (strcmp(text, "Fiducial") == 0 || strcmp(text, "PointList") == 0)
        *type = FIN_MARKUP_POINT_LIST;
    else if (strcmp(text, "Curve") == 0)
        *type = FIN_MARKUP_CURVE;
    else if (strcmp(text, "ClosedCurve") == 0)
        *type = FIN_MARKUP_CLOSED_CURVE;
    else
        return 0;
    return 1;
}

/** An optional string member: NULL if absent; an error if present and not a string. */
static int optional_string(const json_t *object, const char *key, const char **value,
                           const char *path, const char *where)
{
    *value = NULL;
    const json_t *member = json_object_get(object, key);
    if (!member)
        return FIN_OK;
    if (!json_is_string(member))
        return fin_error(FIN_ERR_FORMAT, "%s: %s: \"%s\" must be a string", path, where, key);
    *value = json_string_value(member);
    return FIN_OK;
}

/** The frame and unit of one markup. */
typedef struct markup_frame {
    int ras;      /**< 1: file is RAS, negate x and y */
    double scale; /**< to mm */
} markup_frame;

static int parse_frame(const json_t *markup, const char *path, const char *where, markup_frame *frame,
                       char space[4])
{
    const char *system = NULL, *units = NULL;
    FIN_CALL(optional_string(markup, "coordinateSystem", &system, path, where));
    FIN_CALL(optional_string(markup, "coordinateUnits", &units, path, where));
    frame->ras = 0;
    frame->scale = 1.0;
    if (!system || strcmp(system, "LPS") == 0)
        memcpy(space, "LPS", 4);
    else if (strcmp(system, "RAS") == 0) {
        memcpy(space, "RAS", 4);
        frame->ras = 1;
    } else
        return fin_error(FIN_ERR_FORMAT, "%s: %s: coordinateSystem \"%s\" is not LPS or RAS", path,
                         where, system);
    if (!units || strcmp(units, "mm") == 0)
        frame->scale = 1.0;
    else if (strcmp(units, "um") == 0)
        frame->scale = 1e-3;
    else
        return fin_error(FIN_ERR_FORMAT, "%s: %s: coordinateUnits \"%s\" is not mm or um", path, where,
                         units);
    return FIN_OK;
}

/**
 * Read control point @p i (0-based) of @p points into @p xyz (mm, LPS);
 * @p defined = 0 if it is to be skipped.
 */
static int parse_control_point(const json_t *point, size_t i, const char *path, const char *where,
                               const markup_frame *frame, double xyz[3], const char **label,
                               int *defined)
{
    char place[160];
    *defined = 0;
    *label = "";
    if (!json_is_object(point))
        return fin_error(FIN_ERR_FORMAT, "%s: %s: control point %zu: not a JSON object", path, where,
                         i + 1);
    const char *text = NULL;
    snprintf(place, sizeof place, "%s: control point %zu", where, i + 1);
    FIN_CALL(optional_string(point, "label", &text, path, place));
    if (text)
        *label = text;
    if (text && text[0])
        snprintf(place, sizeof place, "%s: control point %zu (\"%.40s\")", where, i + 1, text);
    const char *status = NULL;
    FIN_CALL(optional_string(point, "positionStatus", &status, path, place));
    if (status && strcmp(status, "defined") != 0)
        return FIN_OK;
    const json_t *position = json_object_get(point, "position");
    if (!position)
        return fin_error(FIN_ERR_FORMAT, "%s: %s: missing \"position\"", path, place);
    json_error_t error;
    double x = 0, y = 0, z = 0;
    if (!json_is_array(position) || json_array_size(position) != 3 ||
        json_unpack_ex((json_t *)position, &error, JSON_STRICT, "[FFF]", &x, &y, &z) != 0)
        return fin_error(FIN_ERR_FORMAT, "%s: %s: \"position\" must be an array of 3 numbers", path,
                         place);
    if (!isfinite(x) || !isfinite(y) || !isfinite(z))
        return fin_error(FIN_ERR_INPUT, "%s: %s: position is not finite", path, place);
    double sign = frame->ras ? -1.0 : 1.0;
    xyz[0] = sign * x * frame->scale;
    xyz[1] = sign * y * frame->scale;
    xyz[2] = z * frame->scale;
    if (!isfinite(xyz[0]) || !isfinite(xyz[1]) || !isfinite(xyz[2]))
        return fin_error(FIN_ERR_INPUT, "%s: %s: position is not finite", path, place);
    *defined = 1;
    return FIN_OK;
}

/** Build the markup from the JSON object of markup number @p index. */
static int parse_markup(const json_t *markup, size_t index, const char *path, fin_markup **out)
{
    int status = FIN_OK;
    fin_markup *m = NULL;
    char where[64];
    snprintf(where, sizeof where, "markup %zu", index);
    *out = NULL;
    if (!json_is_object(markup))
        return fin_error(FIN_ERR_FORMAT, "%s: %s: not a JSON object", path, where);
    const char *type_name = NULL, *name = NULL;
    FIN_CALL(optional_string(markup, "type", &type_name, path, where));
    FIN_CALL(optional_string(markup, "name", &name, path, where));
    if (!type_name)
        return fin_error(FIN_ERR_FORMAT, "%s: %s: missing \"type\"", path, where);
    enum fin_markup_type type;
    if (!parse_type(type_name, &type))
        return fin_error(FIN_ERR_FORMAT, "%s: %s: type \"%s\" is not supported (ClosedCurve, Curve, "
                         "Fiducial or PointList)", path, where, type_name);
    markup_frame frame;
    char space[4] = "LPS";
    FIN_CALL(parse_frame(markup, path, where, &frame, space));
    const json_t *points = json_object_get(markup, "controlPoints");
    if (!points)
        return fin_error(FIN_ERR_FORMAT, "%s: %s: missing \"controlPoints\"", path, where);
    if (!json_is_array(points))
        return fin_error(FIN_ERR_FORMAT, "%s: %s: \"controlPoints\" must be an array", path, where);
    size_t total = json_array_size(points);
    FIN_CALL(markup_allocate(type, name, total, &m));
    memcpy(m->input_space, space, 4);
    for (size_t i = 0; i < total; i++) {
        double xyz[3];
        const char *label;
        int defined;
        FIN_TRY(parse_control_point(json_array_get(points, i), i, path, where, &frame, xyz, &label,
                                    &defined));
        if (!defined)
            continue;
        m->labels[m->n_points] = fin_strdup(label);
        if (!m->labels[m->n_points]) {
            status = fin_error(FIN_ERR_MEMORY, "%s: out of memory", path);
            goto cleanup;
        }
        memcpy(m->points + 3 * m->n_points, xyz, sizeof xyz);
        m->n_points++;
    }
    if (total > m->n_points)
        fin_verbose("%s: %s: skipped %zu control points that are not \"defined\"", path, where,
                    total - m->n_points);
    if (type != FIN_MARKUP_POINT_LIST && m->n_points < 3) {
        status = fin_error(FIN_ERR_INPUT, "%s: %s: %s \"%s\" has %zu defined control points "
                           "(a curve needs at least 3)", path, where, type_name, m->name, m->n_points);
        goto cleanup;
    }
    *out = m;
    m = NULL;
cleanup:
    fin_markup_destroy(&m);
    return status;
}

int fin_markup_read(const char *path, size_t index, fin_markup **out)
{
    int status = FIN_OK;
    json_t *root = NULL;
    *out = NULL;
    FILE *probe = fopen(path, "rb");
    if (!probe)
        return fin_error(FIN_ERR_IO, "%s: cannot open: %s", path, strerror(errno));
    fclose(probe);
    json_error_t error;
    root = json_load_file(path, JSON_REJECT_DUPLICATES, &error);
    if (!root)
        return fin_error(FIN_ERR_FORMAT, "%s: line %d, column %d: %s", path, error.line, error.column,
                         error.text);
    if (!json_is_object(root)) {
        status = fin_error(FIN_ERR_FORMAT, "%s: the top level is not a JSON object", path);
        goto cleanup;
    }
    const json_t *markups = json_object_get(root, "markups");
    if (!markups) {
        status = fin_error(FIN_ERR_FORMAT, "%s: missing \"markups\" (not a Slicer markups file?)", path);
        goto cleanup;
    }
    if (!json_is_array(markups)) {
        status = fin_error(FIN_ERR_FORMAT, "%s: \"markups\" must be an array", path);
        goto cleanup;
    }
    if (index >= json_array_size(markups)) {
        status = fin_error(FIN_ERR_INPUT, "%s: has %zu markups, no markup %zu", path,
                           json_array_size(markups), index);
        goto cleanup;
    }
    FIN_TRY(parse_markup(json_array_get(markups, index), index, path, out));
cleanup:
    json_decref(root);
    return status;
}

/** Slicer's type name for ours. */
static const char *type_name(enum fin_markup_type type)
{
    switch (type) {
    case FIN_MARKUP_CURVE:
        return "Curve";
    case FIN_MARKUP_CLOSED_CURVE:
        return "ClosedCurve";
    case FIN_MARKUP_POINT_LIST:
    default:
        return "Fiducial";
    }
}

/** The JSON document of @p markup (NULL when out of memory). */
static json_t *markup_to_json(const fin_markup *markup)
{
    json_t *points = json_array();
    for (size_t i = 0; points && i < markup->n_points; i++) {
        char id[32];
        snprintf(id, sizeof id, "%zu", i + 1);
        const double *p = markup->points + 3 * i;
        const char *label = markup->labels && markup->labels[i] ? markup->labels[i] : "";
        json_t *point = json_pack("{s:s, s:s, s:[f,f,f], s:s}", "id", id, "label", label, "position",
                                  p[0], p[1], p[2], "positionStatus", "defined");
        if (!point || json_array_append_new(points, point) != 0) {
            json_decref(points);
            return NULL;
        }
    }
    if (!points)
        return NULL;
    json_t *entry = json_pack("{s:s, s:s, s:s, s:s, s:o}", "type", type_name(markup->type), "name",
                              markup->name ? markup->name : "", "coordinateSystem", "LPS",
                              "coordinateUnits", "mm", "controlPoints", points);
    if (!entry)
        return NULL;
    return json_pack("{s:s, s:[o]}", "@schema", MARKUPS_SCHEMA, "markups", entry);
}

int fin_markup_write(const fin_markup *markup, const char *path)
{
    int status = FIN_OK;
    json_t *root = NULL;
    fin_atomic_file output = {0};
    if (markup->type != FIN_MARKUP_POINT_LIST && markup->n_points < 3)
        return fin_error(FIN_ERR_INPUT, "%s: a curve needs at least 3 control points, have %zu", path,
                         markup->n_points);
    for (size_t i = 0; i < 3 * markup->n_points; i++)
        if (!isfinite(markup->points[i]))
            return fin_error(FIN_ERR_INPUT, "%s: control point %zu: position is not finite", path,
                             i / 3 + 1);
    root = markup_to_json(markup);
    if (!root)
        return fin_error(FIN_ERR_MEMORY, "%s: out of memory building the markups JSON", path);
    FIN_TRY(fin_atomic_open(path, &output));
    if (json_dumpf(root, output.stream, JSON_INDENT(2) | JSON_PRESERVE_ORDER | JSON_REAL_PRECISION(17)) != 0 ||
        fputc('\n', output.stream) == EOF) {
        status = fin_error(FIN_ERR_IO, "%s: write failed", path);
        goto cleanup;
    }
    FIN_TRY(fin_atomic_commit(&output));
cleanup:
    if (status != FIN_OK)
        fin_atomic_abort(&output);
    json_decref(root);
    return status;
}
