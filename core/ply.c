/* ply.c: reading PLY surfaces (.ply), ASCII and binary little/big endian.
 *
 * The format (Greg Turk, "The PLY Polygon File Format", 1994):
 *     ply
 *     format ascii|binary_little_endian|binary_big_endian 1.0
 *     comment ... / obj_info ...          (3D Slicer writes "SPACE=RAS|LPS" in a comment)
 *     element vertex N
 *     property <type> x / y / z / ...     (type: char uchar short ushort int uint
 *                                          float double, or int8 ... float64)
 *     element face M
 *     property list <count type> <index type> vertex_indices   (or vertex_index)
 *     element <other> K ...               (skipped)
 *     end_header
 * then the elements in header order, one instance after the other: as text
 * (whitespace-separated) or packed binary values.
 *
 * Vertex properties other than x, y, z become point arrays: nx/ny/nz together
 * as the vector array "Normals", red/green/blue(/alpha) as "RGB" ("RGBA"),
 * any other scalar property as a 1-component array of its name.  Scalar face
 * properties become cell arrays; list properties other than the indices are
 * skipped.  Faces with more than 4 vertices are fan-triangulated.
 * The vertex element must come before the face element (as in every writer
 * we know).  All counts are checked against the bytes left before allocating.
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#include "surface_io.h"

#include "fileio.h"
#include "log.h"
#include "text_scan.h"

#include <math.h>
#include <stdio.h>
#include <string.h>
#include <strings.h>

typedef struct ply_property {
    char name[64];
    enum fin_value_type type;        /* value type (list: index type) */
    enum fin_value_type count_type;  /* list count type; FIN_VALUE_NONE for scalars */
    /* vertex / face targets */
    int target;                      /* -1 none; 0..2 coordinate; else array index + 3 */
    int component;
} ply_property;

typedef struct ply_element {
    char name[64];
    size_t count;
    long line;
    ply_property *properties;
    size_t n_properties;
} ply_element;

typedef struct ply_reader {
    const char *path;
    fin_scan scan;
    int binary, big_endian;
    int ras;
    ply_element *elements;
    size_t n_elements;
    fin_mesh *mesh;
    fin_surface_builder builder;
    fin_raw_array_list point_arrays, cell_arrays;
    int64_t *face_ids;
    size_t face_capacity;
    int have_vertices;
} ply_reader;

static enum fin_value_type ply_type(const fin_token *t)
{
    static const struct {
        const char *name;
        enum fin_value_type type;
    } table[] = {
        {"char", FIN_VALUE_INT8},     {"int8", FIN_VALUE_INT8},     {"uchar", FIN_VALUE_UINT8},
        {"uint8", FIN_VALUE_UINT8},   {"short", FIN_VALUE_INT16},   {"int16", FIN_VALUE_INT16},
        {"ushort", FIN_VALUE_UINT16}, {"uint16", FIN_VALUE_UINT16}, {"int", FIN_VALUE_INT32},
        {"int32", FIN_VALUE_INT32},   {"uint", FIN_VALUE_UINT32},   {"uint32", FIN_VALUE_UINT32},
        {"float", FIN_VALUE_FLOAT32}, {"float32", FIN_VALUE_FLOAT32}, {"double", FIN_VALUE_FLOAT64},
        {"float64", FIN_VALUE_FLOAT64},
    };
    for (size_t i = 0; i < sizeof table / sizeof table[0]; i++)
        if (fin_token_is(t, table[i].name))
            return table[i].type;
    return FIN_VALUE_NONE;
}

static void free_elements(ply_reader *r)
{
    for (size_t i = 0; i < r->n_elements; i++)
        fin_free(r->elements[i].properties);
    fin_free(r->elements);
    r->elements = NULL;
    r->n_elements = 0;
}

/* --- header ------------------------------------------------------------------------ */

static int header_error(ply_reader *r, long line, const char *message)
{
    return fin_error(FIN_ERR_FORMAT, "%s: line %ld: %s", r->path, line, message);
}

static int parse_type(ply_reader *r, fin_scan *words, long line, enum fin_value_type *type)
{
    fin_token t;
    char message[96], shown[32];
    if (!fin_scan_next(words, &t))
        return header_error(r, line, "property without a type");
    *type = ply_type(&t);
    if (*type == FIN_VALUE_NONE) {
        fin_token_copy(&t, shown, sizeof shown);
        snprintf(message, sizeof message, "unknown property type '%s'", shown);
        return header_error(r, line, message);
    }
    return FIN_OK;
}

static int read_header(ply_reader *r)
{
    const char *text;
    size_t length;
    long line = r->scan.line;
    fin_scan_rest_of_line(&r->scan, &text, &length);
    if (length != 3 || memcmp(text, "ply", 3) != 0)
        return header_error(r, 1, "not a PLY file (expected 'ply')");
    int have_format = 0;
    for (;;) {
        if (r->scan.pos >= r->scan.size)
            return header_error(r, r->scan.line, "end of file before 'end_header'");
        line = r->scan.line;
        fin_scan_rest_of_line(&r->scan, &text, &length);
        fin_scan words;
        fin_scan_init(&words, r->path, text, length);
        fin_token t;
        if (!fin_scan_next(&words, &t))
            continue;
        if (fin_token_is(&t, "end_header"))
            break;
        if (fin_token_is(&t, "comment") || fin_token_is(&t, "obj_info")) {
            if (r->ras < 0)
                r->ras = fin_space_tag(text, length);
            continue;
        }
        if (fin_token_is(&t, "format")) {
            fin_scan_next(&words, &t);
            if (fin_token_is(&t, "ascii"))
                r->binary = 0;
            else if (fin_token_is(&t, "binary_little_endian"))
                r->binary = 1, r->big_endian = 0;
            else if (fin_token_is(&t, "binary_big_endian"))
                r->binary = 1, r->big_endian = 1;
            else
                return header_error(r, line, "unknown format (ascii, binary_little_endian, "
                                             "binary_big_endian)");
            have_format = 1;
            continue;
        }
        if (fin_token_is(&t, "element")) {
            ply_element *grown = fin_realloc_array(r->elements, r->n_elements + 1, sizeof *grown);
            if (!grown)
                return fin_error(FIN_ERR_MEMORY, "%s: out of memory", r->path);
            r->elements = grown;
            ply_element *e = &r->elements[r->n_elements++];
            memset(e, 0, sizeof *e);
            e->line = line;
            int64_t count;
            if (!fin_scan_next(&words, &t))
                return header_error(r, line, "element without a name");
            fin_token_copy(&t, e->name, sizeof e->name);
            if (!fin_scan_next(&words, &t) || !fin_parse_int64(t.text, t.length, &count) ||
                count < 0)
                return header_error(r, line, "element count is not a non-negative integer");
            e->count = (size_t)count;
            continue;
        }
        if (fin_token_is(&t, "property")) {
            if (!r->n_elements)
                return header_error(r, line, "property before any element");
            ply_element *e = &r->elements[r->n_elements - 1];
            ply_property *grown =
                fin_realloc_array(e->properties, e->n_properties + 1, sizeof *grown);
            if (!grown)
                return fin_error(FIN_ERR_MEMORY, "%s: out of memory", r->path);
            e->properties = grown;
            ply_property *p = &e->properties[e->n_properties++];
            memset(p, 0, sizeof *p);
            p->target = -1;
            fin_token peek;
            if (fin_scan_peek(&words, &peek) && fin_token_is(&peek, "list")) {
                fin_scan_next(&words, &peek);
                FIN_CALL(parse_type(r, &words, line, &p->count_type));
                if (!fin_value_is_int(p->count_type))
                    return header_error(r, line, "list count type must be an integer type");
            }
            FIN_CALL(parse_type(r, &words, line, &p->type));
            if (!fin_scan_next(&words, &t))
                return header_error(r, line, "property without a name");
            fin_token_copy(&t, p->name, sizeof p->name);
            continue;
        }
        char message[96], shown[32];
        fin_token_copy(&t, shown, sizeof shown);
        snprintf(message, sizeof message, "unknown header keyword '%s'", shown);
        return header_error(r, line, message);
    }
    if (!have_format)
        return header_error(r, line, "no 'format' line in the header");
    return FIN_OK;
}

/* --- data ------------------------------------------------------------------------- */

/* Smallest number of bytes one instance of @p e can take. */
static size_t min_instance_bytes(const ply_reader *r, const ply_element *e)
{
    size_t bytes = 0;
    for (size_t i = 0; i < e->n_properties; i++) {
        const ply_property *p = &e->properties[i];
        if (r->binary)
            bytes += fin_value_size(p->count_type != FIN_VALUE_NONE ? p->count_type : p->type);
        else
            bytes += 2;
    }
    return bytes ? bytes : 1;
}

static int check_count(ply_reader *r, const ply_element *e)
{
    size_t need = min_instance_bytes(r, e), left = r->scan.size - r->scan.pos;
    if (e->count > 0 && (e->count > left / need + 1 || (e->count - 1) * need + 1 > left))
        return fin_error(FIN_ERR_FORMAT,
                         "%s: line %ld: element %s declares %zu instances but only %zu bytes are "
                         "left in the file",
                         r->path, e->line, e->name, e->count, left);
    return FIN_OK;
}

/* Place of the current value: line (ASCII) or byte offset (binary). */
static const char *here(ply_reader *r, char *buffer, size_t size)
{
    if (r->binary)
        snprintf(buffer, size, "byte offset %zu", r->scan.pos);
    else
        snprintf(buffer, size, "line %ld", r->scan.line);
    return buffer;
}

/* Next value of @p type. */
static int read_value(ply_reader *r, enum fin_value_type type, const ply_element *e, size_t index,
                      double *value)
{
    char place[48];
    if (r->binary) {
        const unsigned char *bytes;
        size_t at = r->scan.pos;
        if (fin_value_size(type) > r->scan.size - r->scan.pos)
            return fin_error(FIN_ERR_FORMAT, "%s: byte offset %zu: file ends inside %s %zu",
                             r->path, at, e->name, index);
        fin_scan_bytes(&r->scan, fin_value_size(type), e->name, &bytes);
        fin_value_decode(bytes, 1, type, r->big_endian, value);
        return FIN_OK;
    }
    fin_token t;
    if (!fin_scan_next(&r->scan, &t))
        return fin_error(FIN_ERR_FORMAT, "%s: %s: file ends inside %s %zu", r->path,
                         here(r, place, sizeof place), e->name, index);
    if (!fin_parse_double(t.text, t.length, value) ||
        (fin_value_is_int(type) && *value != floor(*value)))
        return fin_error(FIN_ERR_FORMAT, "%s: line %ld: %s %zu: '%.*s' is not %s", r->path,
                         t.line, e->name, index, (int)(t.length > 32 ? 32 : t.length), t.text,
                         fin_value_is_int(type) ? "an integer" : "a number");
    return FIN_OK;
}

static int is_index_list(const ply_property *p)
{
    return p->count_type != FIN_VALUE_NONE &&
           (strcmp(p->name, "vertex_indices") == 0 || strcmp(p->name, "vertex_index") == 0);
}

/* Group vertex properties into coordinates and arrays; create the arrays. */
static int plan_vertex_arrays(ply_reader *r, ply_element *e)
{
    static const struct {
        const char *array;
        const char *parts[4];
        int n;
        int vector;
    } groups[] = {
        {"Normals", {"nx", "ny", "nz", NULL}, 3, 1},
        {"RGBA", {"red", "green", "blue", "alpha"}, 4, 0},
        {"RGB", {"red", "green", "blue", NULL}, 3, 0},
    };
    const char *xyz[3] = {"x", "y", "z"};
    int found[3] = {0, 0, 0};
    for (size_t i = 0; i < e->n_properties; i++) {
        ply_property *p = &e->properties[i];
        if (p->count_type != FIN_VALUE_NONE)
            continue;
        for (int k = 0; k < 3; k++)
            if (strcmp(p->name, xyz[k]) == 0 && !found[k]) {
                p->target = k;
                found[k] = 1;
            }
    }
    if (!found[0] || !found[1] || !found[2])
        return fin_error(FIN_ERR_FORMAT, "%s: line %ld: element vertex lacks x, y or z", r->path,
                         e->line);
    for (size_t g = 0; g < sizeof groups / sizeof groups[0]; g++) {
        ply_property *parts[4] = {NULL, NULL, NULL, NULL};
        int all = 1, is_int = 1;
        for (int k = 0; k < groups[g].n; k++) {
            for (size_t i = 0; i < e->n_properties; i++)
                if (e->properties[i].target < 0 && e->properties[i].count_type == FIN_VALUE_NONE &&
                    strcmp(e->properties[i].name, groups[g].parts[k]) == 0)
                    parts[k] = &e->properties[i];
            if (!parts[k])
                all = 0;
            else if (!fin_value_is_int(parts[k]->type))
                is_int = 0;
        }
        if (!all)
            continue;
        fin_raw_array *array;
        FIN_CALL(fin_raw_array_create(r->path, groups[g].array, groups[g].n, e->count, is_int,
                                      &array));
        array->is_vector = groups[g].vector && !is_int;
        int target = (int)r->point_arrays.count + 3;
        FIN_CALL(fin_raw_array_list_append(&r->point_arrays, &array));
        for (int k = 0; k < groups[g].n; k++) {
            parts[k]->target = target;
            parts[k]->component = k;
        }
    }
    for (size_t i = 0; i < e->n_properties; i++) {
        ply_property *p = &e->properties[i];
        if (p->target >= 0 || p->count_type != FIN_VALUE_NONE)
            continue;
        fin_raw_array *array;
        FIN_CALL(fin_raw_array_create(r->path, p->name, 1, e->count, fin_value_is_int(p->type),
                                      &array));
        p->target = (int)r->point_arrays.count + 3;
        p->component = 0;
        FIN_CALL(fin_raw_array_list_append(&r->point_arrays, &array));
    }
    return FIN_OK;
}

static int read_vertices(ply_reader *r, ply_element *e)
{
    int status = FIN_OK;
    double *xyz = NULL;
    char place[48];
    FIN_TRY(plan_vertex_arrays(r, e));
    size_t bytes;
    FIN_TRY(fin_size_multiply(e->count, 3 * sizeof *xyz, r->path, "vertices", &bytes));
    xyz = fin_malloc(bytes);
    if (!xyz) {
        status = fin_error(FIN_ERR_MEMORY, "%s: out of memory for %zu vertices", r->path, e->count);
        goto cleanup;
    }
    for (size_t v = 0; v < e->count; v++) {
        for (size_t i = 0; i < e->n_properties; i++) {
            ply_property *p = &e->properties[i];
            double value;
            if (p->count_type != FIN_VALUE_NONE) { /* a list: skip it */
                double count;
                FIN_TRY(read_value(r, p->count_type, e, v, &count));
                if (count < 0 || count > (double)(r->scan.size - r->scan.pos)) {
                    status = fin_error(FIN_ERR_FORMAT, "%s: %s: vertex %zu: bad list length %.0f",
                                       r->path, here(r, place, sizeof place), v, count);
                    goto cleanup;
                }
                for (size_t k = 0; k < (size_t)count; k++)
                    FIN_TRY(read_value(r, p->type, e, v, &value));
                continue;
            }
            FIN_TRY(read_value(r, p->type, e, v, &value));
            if (p->target >= 0 && p->target < 3) {
                if (!isfinite(value)) {
                    status = fin_error(FIN_ERR_INPUT, "%s: %s: vertex %zu: coordinate %s is not finite",
                                       r->path, here(r, place, sizeof place), v, p->name);
                    goto cleanup;
                }
                xyz[3 * v + (size_t)p->target] = value;
            } else if (p->target >= 3) {
                fin_raw_array *a = r->point_arrays.items[p->target - 3];
                a->values[v * (size_t)a->components + (size_t)p->component] = value;
            }
        }
    }
    FIN_TRY(fin_mesh_create(&r->mesh));
    FIN_TRY(fin_mesh_set_points(r->mesh, e->count, xyz));
    fin_surface_builder_init(&r->builder, r->path, r->mesh);
    r->have_vertices = 1;
cleanup:
    fin_free(xyz);
    return status;
}

static int read_faces(ply_reader *r, ply_element *e)
{
    char place[48];
    if (!r->have_vertices)
        return fin_error(FIN_ERR_FORMAT, "%s: line %ld: element face before element vertex",
                         r->path, e->line);
    int have_indices = 0;
    for (size_t i = 0; i < e->n_properties; i++) {
        ply_property *p = &e->properties[i];
        if (is_index_list(p) && !have_indices) {
            have_indices = 1;
            p->target = 0;
            if (!fin_value_is_int(p->type))
                return fin_error(FIN_ERR_FORMAT, "%s: line %ld: face indices must be integers",
                                 r->path, e->line);
        } else if (p->count_type == FIN_VALUE_NONE) {
            fin_raw_array *array;
            FIN_CALL(fin_raw_array_create(r->path, p->name, 1, e->count, fin_value_is_int(p->type),
                                          &array));
            p->target = (int)r->cell_arrays.count + 3;
            FIN_CALL(fin_raw_array_list_append(&r->cell_arrays, &array));
        }
    }
    if (!have_indices)
        return fin_error(FIN_ERR_FORMAT, "%s: line %ld: element face has no vertex_indices list",
                         r->path, e->line);
    for (size_t f = 0; f < e->count; f++) {
        fin_token next;
        long line = !r->binary && fin_scan_peek(&r->scan, &next) ? next.line : r->scan.line;
        size_t offset = r->scan.pos;
        for (size_t i = 0; i < e->n_properties; i++) {
            ply_property *p = &e->properties[i];
            double value;
            if (p->count_type == FIN_VALUE_NONE) {
                FIN_CALL(read_value(r, p->type, e, f, &value));
                if (p->target >= 3)
                    r->cell_arrays.items[p->target - 3]->values[f] = value;
                continue;
            }
            double count;
            FIN_CALL(read_value(r, p->count_type, e, f, &count));
            size_t left = r->scan.size - r->scan.pos;
            if (count < 0 || count > (double)left) {
                return fin_error(FIN_ERR_FORMAT, "%s: %s: face %zu: bad list length %.0f", r->path,
                                 here(r, place, sizeof place), f, count);
            }
            size_t n = (size_t)count;
            if (p->target == 0 && n > r->face_capacity) {
                int64_t *grown = fin_realloc_array(r->face_ids, n, sizeof *grown);
                if (!grown)
                    return fin_error(FIN_ERR_MEMORY, "%s: out of memory", r->path);
                r->face_ids = grown;
                r->face_capacity = n;
            }
            for (size_t k = 0; k < n; k++) {
                FIN_CALL(read_value(r, p->type, e, f, &value));
                if (p->target != 0)
                    continue;
                if (!(value >= 0 && value < (double)r->mesh->n_points)) {
                    if (r->binary)
                        return fin_error(FIN_ERR_INPUT,
                                         "%s: face %zu (byte offset %zu): point index %.17g out of "
                                         "range [0, %zu)",
                                         r->path, f, offset, value, r->mesh->n_points);
                    return fin_error(FIN_ERR_INPUT,
                                     "%s: line %ld: face %zu: point index %.17g out of range [0, %zu)",
                                     r->path, line, f, value, r->mesh->n_points);
                }
                r->face_ids[k] = (int64_t)value;
            }
            if (p->target == 0) {
                if (r->binary)
                    FIN_CALL(fin_surface_add_polygon(&r->builder, r->face_ids, n, f,
                                                     "face", (long)f));
                else
                    FIN_CALL(fin_surface_add_polygon(&r->builder, r->face_ids, n, f, "line", line));
            }
        }
    }
    return FIN_OK;
}

/* Skip the instances of an element we do not use. */
static int skip_element(ply_reader *r, ply_element *e)
{
    char place[48];
    for (size_t j = 0; j < e->count; j++)
        for (size_t i = 0; i < e->n_properties; i++) {
            ply_property *p = &e->properties[i];
            double value, count = 1;
            if (p->count_type != FIN_VALUE_NONE) {
                FIN_CALL(read_value(r, p->count_type, e, j, &count));
                if (count < 0 || count > (double)(r->scan.size - r->scan.pos))
                    return fin_error(FIN_ERR_FORMAT, "%s: %s: %s %zu: bad list length %.0f",
                                     r->path, here(r, place, sizeof place), e->name, j, count);
            }
            for (size_t k = 0; k < (size_t)count; k++)
                FIN_CALL(read_value(r, p->type, e, j, &value));
        }
    return FIN_OK;
}

/**
 * Read a PLY file (ASCII, binary little or big endian).
 * @param[in]  path  file name (named in every error, with the line or byte offset)
 * @param[out] out   new validated mesh in LPS; vertex / face properties as arrays
 * @return FIN_OK, FIN_ERR_IO, FIN_ERR_FORMAT, FIN_ERR_INPUT, FIN_ERR_MEMORY
 */
int fin_ply_read(const char *path, fin_mesh **out)
{
    int status = FIN_OK;
    char *data = NULL;
    size_t size = 0;
    ply_reader r;
    memset(&r, 0, sizeof r);
    r.path = path;
    r.ras = -1;
    *out = NULL;
    FIN_TRY(fin_file_read_all(path, &data, &size));
    fin_scan_init(&r.scan, path, data, size);
    FIN_TRY(read_header(&r));
    int faces_seen = 0;
    for (size_t i = 0; i < r.n_elements; i++) {
        ply_element *e = &r.elements[i];
        FIN_TRY(check_count(&r, e));
        if (strcmp(e->name, "vertex") == 0 && !r.have_vertices) {
            FIN_TRY(read_vertices(&r, e));
        } else if (strcmp(e->name, "face") == 0 && !faces_seen) {
            FIN_TRY(read_faces(&r, e));
            faces_seen = 1;
        } else {
            fin_verbose("%s: element %s (%zu) skipped", path, e->name, e->count);
            FIN_TRY(skip_element(&r, e));
        }
    }
    if (!r.have_vertices) {
        status = fin_error(FIN_ERR_FORMAT, "%s: no vertex element", path);
        goto cleanup;
    }
    fin_surface_builder_report(&r.builder);
    FIN_TRY(fin_surface_set_input_space(r.mesh, r.ras == 1));
    if (r.ras == 1)
        fin_raw_arrays_to_lps(&r.point_arrays);
    FIN_TRY(fin_raw_arrays_attach(r.mesh, &r.point_arrays, 0, NULL, 0, path));
    size_t n_faces = 0;
    for (size_t i = 0; i < r.n_elements; i++)
        if (strcmp(r.elements[i].name, "face") == 0) {
            n_faces = r.elements[i].count;
            break;
        }
    FIN_TRY(fin_raw_arrays_attach(r.mesh, &r.cell_arrays, 1, r.builder.parent, n_faces, path));
    FIN_TRY(fin_mesh_validate(r.mesh, path));
    *out = r.mesh;
    r.mesh = NULL;
cleanup:
    fin_surface_builder_free(&r.builder);
    fin_mesh_destroy(&r.mesh);
    fin_raw_array_list_clear(&r.point_arrays);
    fin_raw_array_list_clear(&r.cell_arrays);
    fin_free(r.face_ids);
    free_elements(&r);
    fin_free(data);
    return status;
}
