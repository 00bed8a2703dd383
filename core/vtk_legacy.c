/* vtk_legacy.c: legacy VTK files (.vtk), reading and writing.
 *
 * The format (VTK User's Guide, "VTK File Formats", legacy part):
 *     # vtk DataFile Version x.y
 *     title line                       (3D Slicer writes "SPACE=RAS|LPS" in it)
 *     ASCII | BINARY                   (binary values are big-endian)
 *     DATASET POLYDATA | UNSTRUCTURED_GRID
 *     POINTS n type                    then 3n values
 *     POLYGONS n size                  old layout: n cells of (count, ids...), size values
 *     POLYGONS n+1 m                   version 5.1: OFFSETS type (n+1 values),
 *                                      CONNECTIVITY type (m values)
 *     (VERTICES, LINES, TRIANGLE_STRIPS the same; CELLS + CELL_TYPES in a grid)
 *     POINT_DATA n / CELL_DATA n       followed by SCALARS name type [ncomp]
 *                                      + LOOKUP_TABLE, VECTORS, NORMALS, TENSORS,
 *                                      TEXTURE_COORDINATES, COLOR_SCALARS,
 *                                      GLOBAL_IDS, PEDIGREE_IDS, FIELD name k
 *                                      (k arrays: name ncomp ntuples type, values),
 *                                      each possibly followed by a METADATA block
 *                                      that ends at an empty line.
 * Polydata cell ids (and so cell data) run verts, lines, polys, strips.
 * Names are %XX-encoded where they hold spaces or non-printing characters.
 * In binary files "vtkIdType" values are 4-byte ints (VTK writes them so) and
 * long is 8 bytes (LP64).
 *
 * Reading builds triangles/quads (fan-triangulating larger polygons, splitting
 * strips; a grid keeps types 5, 6, 7, 8 (as a quad), 9 and skips the others
 * with a warning); cell data follow the split.  Every count is checked
 * against the bytes left in the file before anything is allocated.
 *
 * Writing produces version 4.2 POLYDATA (what Slicer writes and every VTK
 * since 4 reads): POINTS as double (%.17g in ASCII, so that a round trip is
 * exact), POLYGONS in the old layout, and every point and cell array in one
 * FIELD block per section (VTK reads all FIELD arrays, whereas only the first
 * SCALARS section is read by default).  Integer arrays are written as int,
 * real ones as double.  In RAS output x and y of points and of every real
 * 3-component array are negated and the title says SPACE=RAS.
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#include "surface_io.h"

#include "fileio.h"
#include "log.h"
#include "text_scan.h"

#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <strings.h>

/* A cell block as read: n cells in offsets (n+1) / connectivity form. */
typedef struct legacy_cells {
    int present;
    size_t n;
    int64_t *offsets;
    int64_t *connectivity;
    const char *section;  /* "POLYGONS", ... for messages */
    /* where the connectivity values are, to name the place of a bad index */
    size_t data_pos;
    long data_line;
    int binary;
    size_t value_width;   /* binary: bytes per value */
    int old_layout;       /* connectivity value k is file value k + (cell+1) */
} legacy_cells;

typedef struct legacy_reader {
    const char *path;
    fin_scan scan;
    int binary;
    int ras;
    int grid;             /* UNSTRUCTURED_GRID */
    int have_points;
    size_t n_points;
    double *points;
    legacy_cells verts, lines, polys, strips, cells;
    double *cell_types;
    size_t n_cell_types;
    fin_raw_array_list point_arrays, cell_arrays;
    int section;          /* 0 none, 1 POINT_DATA, 2 CELL_DATA */
    size_t section_tuples;
} legacy_reader;

/* --- small helpers ----------------------------------------------------------- */

static const char *place_of(legacy_reader *r, const fin_token *t, char *buffer, size_t size)
{
    return fin_scan_place(&r->scan, t, buffer, size);
}

static enum fin_value_type legacy_type(const fin_token *t, int *is_bit, int *is_string)
{
    static const struct {
        const char *name;
        enum fin_value_type type;
    } table[] = {
        {"unsigned_char", FIN_VALUE_UINT8},   {"char", FIN_VALUE_INT8},
        {"signed_char", FIN_VALUE_INT8},      {"unsigned_short", FIN_VALUE_UINT16},
        {"short", FIN_VALUE_INT16},           {"unsigned_int", FIN_VALUE_UINT32},
        {"int", FIN_VALUE_INT32},             {"unsigned_long", FIN_VALUE_UINT64},
        {"long", FIN_VALUE_INT64},            {"float", FIN_VALUE_FLOAT32},
        {"double", FIN_VALUE_FLOAT64},        {"vtkIdType", FIN_VALUE_INT32},
        {"vtktypeint8", FIN_VALUE_INT8},      {"vtktypeuint8", FIN_VALUE_UINT8},
        {"vtktypeint16", FIN_VALUE_INT16},    {"vtktypeuint16", FIN_VALUE_UINT16},
        {"vtktypeint32", FIN_VALUE_INT32},    {"vtktypeuint32", FIN_VALUE_UINT32},
        {"vtktypeint64", FIN_VALUE_INT64},    {"vtktypeuint64", FIN_VALUE_UINT64},
        {"vtktypefloat32", FIN_VALUE_FLOAT32}, {"vtktypefloat64", FIN_VALUE_FLOAT64},
        {"unsigned_long_long", FIN_VALUE_UINT64}, {"long_long", FIN_VALUE_INT64},
    };
    *is_bit = fin_token_is(t, "bit");
    *is_string = fin_token_is(t, "string") || fin_token_is(t, "utf8_string") ||
                 fin_token_is(t, "variant");
    if (*is_bit)
        return FIN_VALUE_UINT8;
    for (size_t i = 0; i < sizeof table / sizeof table[0]; i++)
        if (fin_token_is(t, table[i].name))
            return table[i].type;
    return FIN_VALUE_NONE;
}

static int hex_digit(char c)
{
    if (c >= '0' && c <= '9')
        return c - '0';
    if (c >= 'a' && c <= 'f')
        return c - 'a' + 10;
    if (c >= 'A' && c <= 'F')
        return c - 'A' + 10;
    return -1;
}

/* Decode a %XX-encoded name. */
static void decode_name(const fin_token *t, char *name, size_t size)
{
    size_t n = 0;
    for (size_t i = 0; i < t->length && n + 1 < size; i++) {
        char c = t->text[i];
        if (c == '%' && i + 2 < t->length + 1 && hex_digit(t->text[i + 1]) >= 0 &&
            hex_digit(t->text[i + 2]) >= 0) {
            name[n++] = (char)(hex_digit(t->text[i + 1]) * 16 + hex_digit(t->text[i + 2]));
            i += 2;
        } else {
            name[n++] = c;
        }
    }
    name[n] = '\0';
}

/* Where binary data after the current header line starts. */
static size_t binary_data_pos(const legacy_reader *r)
{
    fin_scan probe = r->scan;
    fin_scan_skip_line(&probe);
    return probe.pos;
}

/* Read a data type token; errors name the place. */
static int read_type(legacy_reader *r, const char *what, enum fin_value_type *type, int *is_bit,
                     int *is_string)
{
    fin_token t;
    char place[48], shown[40];
    FIN_CALL(fin_scan_word(&r->scan, what, &t));
    *type = legacy_type(&t, is_bit, is_string);
    if (*type == FIN_VALUE_NONE && !*is_string) {
        fin_token_copy(&t, shown, sizeof shown);
        return fin_error(FIN_ERR_FORMAT, "%s: %s: %s: unknown data type '%s'", r->path,
                         place_of(r, &t, place, sizeof place), what, shown);
    }
    if (*is_bit && r->binary)
        return fin_error(FIN_ERR_FORMAT, "%s: %s: %s: binary bit arrays are not supported",
                         r->path, place_of(r, &t, place, sizeof place), what);
    return FIN_OK;
}

/*
 * Read @p count values of @p type (text or binary) into *values (allocated
 * here after checking that the file can hold them).  For binary data the
 * scanner must stand on the header line, whose rest is skipped.
 */
static int read_values(legacy_reader *r, size_t count, enum fin_value_type type, int finite,
                       const char *what, double **values)
{
    *values = NULL;
    size_t bytes = 0, width = fin_value_size(type);
    const unsigned char *raw;
    char place[48];
    if (r->binary) {
        FIN_CALL(fin_size_multiply(count, width, r->path, what, &bytes));
        fin_scan_skip_line(&r->scan);
        size_t at = r->scan.pos;
        FIN_CALL(fin_scan_bytes(&r->scan, bytes, what, &raw));
        double *v = fin_malloc(count * sizeof *v);
        if (!v)
            return fin_error(FIN_ERR_MEMORY, "%s: out of memory for %s (%zu values)", r->path,
                             what, count);
        fin_value_decode(raw, count, type, 1, v);
        if (finite)
            for (size_t i = 0; i < count; i++)
                if (!isfinite(v[i])) {
                    fin_free(v);
                    return fin_error(FIN_ERR_INPUT, "%s: byte offset %zu: %s: value %zu is not finite",
                                     r->path, at + i * width, what, i);
                }
        *values = v;
        return FIN_OK;
    }
    FIN_CALL(fin_scan_count_fits(&r->scan, count, 2, what));
    FIN_CALL(fin_size_multiply(count, sizeof(double), r->path, what, &bytes));
    double *v = fin_malloc(bytes);
    if (!v)
        return fin_error(FIN_ERR_MEMORY, "%s: %s: out of memory for %s (%zu values)", r->path,
                         fin_scan_here(&r->scan, place, sizeof place), what, count);
    int status = fin_scan_doubles(&r->scan, count, v, finite, what);
    if (status != FIN_OK) {
        fin_free(v);
        return status;
    }
    *values = v;
    return FIN_OK;
}

/* Skip a METADATA block (after array data): lines up to an empty line. */
static void skip_metadata(legacy_reader *r)
{
    fin_token t;
    if (!fin_scan_peek(&r->scan, &t) || !fin_token_is(&t, "METADATA"))
        return;
    fin_scan_next(&r->scan, &t);
    fin_scan_skip_line(&r->scan);
    while (r->scan.pos < r->scan.size) {
        const char *text;
        size_t length;
        fin_scan_rest_of_line(&r->scan, &text, &length);
        size_t k = 0;
        while (k < length && (text[k] == ' ' || text[k] == '\t'))
            k++;
        if (k == length)
            break;
    }
}

/* Skip the text lines of a string array (ASCII only: one value a line). */
static int skip_strings(legacy_reader *r, size_t count, const char *what)
{
    char place[48];
    if (r->binary)
        return fin_error(FIN_ERR_FORMAT, "%s: %s: %s: binary string arrays are not supported",
                         r->path, fin_scan_here(&r->scan, place, sizeof place), what);
    fin_scan_skip_line(&r->scan);
    for (size_t i = 0; i < count; i++) {
        if (r->scan.pos >= r->scan.size)
            return fin_error(FIN_ERR_FORMAT, "%s: %s: unexpected end of file in %s", r->path,
                             fin_scan_here(&r->scan, place, sizeof place), what);
        fin_scan_skip_line(&r->scan);
    }
    fin_verbose("%s: string array %s skipped", r->path, what);
    return FIN_OK;
}

/* Read a count that must be a non-negative integer. */
static int read_count(legacy_reader *r, const char *what, size_t *count)
{
    int64_t v;
    FIN_CALL(fin_scan_int64(&r->scan, what, 0, INT64_MAX, &v));
    if ((uint64_t)v > SIZE_MAX)
        return fin_error(FIN_ERR_FORMAT, "%s: %s too large", r->path, what);
    *count = (size_t)v;
    return FIN_OK;
}

/* Add an array to the current section's list (takes ownership). */
static int keep_array(legacy_reader *r, fin_raw_array **array, const fin_token *where)
{
    char place[48];
    if (r->section == 0) {
        fin_verbose("%s: %s: data set field array %s skipped", r->path,
                    place_of(r, where, place, sizeof place), (*array)->name);
        fin_raw_array_destroy(array);
        return FIN_OK;
    }
    return fin_raw_array_list_append(r->section == 1 ? &r->point_arrays : &r->cell_arrays, array);
}

/*
 * Read an attribute array of the current section: @p components values per
 * tuple of @p type; @p is_vector marks directions.
 */
static int read_attribute(legacy_reader *r, const char *name, int components,
                          enum fin_value_type type, int is_bit, int is_vector, const fin_token *where)
{
    int status = FIN_OK;
    fin_raw_array *array = NULL;
    double *values = NULL;
    size_t count;
    char what[300];
    snprintf(what, sizeof what, "array %s", name);
    FIN_TRY(fin_size_multiply(r->section_tuples, (size_t)components, r->path, what, &count));
    FIN_TRY(read_values(r, count, type, 0, what, &values));
    FIN_TRY(fin_raw_array_create(r->path, name, components, r->section_tuples,
                                 fin_value_is_int(type) || is_bit, &array));
    fin_free(array->values);
    array->values = values;
    values = NULL;
    array->is_vector = is_vector && !array->is_int && components == 3;
    skip_metadata(r);
    FIN_TRY(keep_array(r, &array, where));
cleanup:
    fin_free(values);
    fin_raw_array_destroy(&array);
    return status;
}

/* --- sections ----------------------------------------------------------------- */

static int read_field(legacy_reader *r, const fin_token *keyword)
{
    fin_token t;
    size_t n_arrays;
    FIN_CALL(fin_scan_word(&r->scan, "FIELD name", &t));
    FIN_CALL(read_count(r, "FIELD array count", &n_arrays));
    for (size_t i = 0; i < n_arrays; i++) {
        fin_token name_token;
        char name[256], what[300], place[48];
        FIN_CALL(fin_scan_word(&r->scan, "field array name", &name_token));
        if (fin_token_is(&name_token, "NULL_ARRAY"))
            continue;
        decode_name(&name_token, name, sizeof name);
        snprintf(what, sizeof what, "field array %s", name);
        int64_t components;
        size_t tuples, count;
        enum fin_value_type type;
        int is_bit, is_string;
        FIN_CALL(fin_scan_int64(&r->scan, "number of components", 1, 1 << 20, &components));
        FIN_CALL(read_count(r, "number of tuples", &tuples));
        FIN_CALL(read_type(r, what, &type, &is_bit, &is_string));
        FIN_CALL(fin_size_multiply(tuples, (size_t)components, r->path, what, &count));
        if (is_string) {
            FIN_CALL(skip_strings(r, count, what));
            skip_metadata(r);
            continue;
        }
        if (r->section != 0 && tuples != r->section_tuples)
            return fin_error(FIN_ERR_FORMAT, "%s: %s: %s has %zu tuples, the section has %zu",
                             r->path, place_of(r, &name_token, place, sizeof place), what, tuples,
                             r->section_tuples);
        int status = FIN_OK;
        fin_raw_array *array = NULL;
        double *values = NULL;
        status = read_values(r, count, type, 0, what, &values);
        if (status == FIN_OK)
            status = fin_raw_array_create(r->path, name, (int)components, tuples,
                                          fin_value_is_int(type) || is_bit, &array);
        if (status != FIN_OK) {
            fin_free(values);
            return status;
        }
        fin_free(array->values);
        array->values = values;
        array->is_vector = !array->is_int && components == 3;
        skip_metadata(r);
        FIN_CALL(keep_array(r, &array, keyword));
    }
    return FIN_OK;
}

static int read_points(legacy_reader *r, const fin_token *keyword)
{
    char place[48];
    enum fin_value_type type;
    int is_bit, is_string;
    if (r->have_points)
        return fin_error(FIN_ERR_FORMAT, "%s: %s: second POINTS section", r->path,
                         place_of(r, keyword, place, sizeof place));
    FIN_CALL(read_count(r, "number of points", &r->n_points));
    FIN_CALL(read_type(r, "POINTS", &type, &is_bit, &is_string));
    if (is_string || is_bit)
        return fin_error(FIN_ERR_FORMAT, "%s: %s: POINTS must be numbers", r->path,
                         place_of(r, keyword, place, sizeof place));
    size_t count;
    FIN_CALL(fin_size_multiply(r->n_points, 3, r->path, "POINTS", &count));
    FIN_CALL(read_values(r, count, type, 1, "POINTS", &r->points));
    r->have_points = 1;
    skip_metadata(r);
    return FIN_OK;
}

/* Convert a value read as double into an id (integral, >= 0 where asked). */
static int as_id(double v, int64_t *id)
{
    if (!(v >= -9.0e15 && v <= 9.0e15) || v != floor(v))
        return 0;
    *id = (int64_t)v;
    return 1;
}

/* Cell block of either layout.  The keyword and its two numbers were not read yet. */
static int read_cells(legacy_reader *r, const fin_token *keyword, legacy_cells *cells,
                      const char *section)
{
    int status = FIN_OK;
    char place[48];
    double *values = NULL, *offsets = NULL;
    size_t first, second;
    if (cells->present)
        return fin_error(FIN_ERR_FORMAT, "%s: %s: second %s section", r->path,
                         place_of(r, keyword, place, sizeof place), section);
    FIN_CALL(read_count(r, "number of cells", &first));
    FIN_CALL(read_count(r, "cell list size", &second));
    cells->present = 1;
    cells->section = section;
    fin_token next;
    if (fin_scan_peek(&r->scan, &next) && fin_token_is(&next, "OFFSETS")) {
        /* Version 5.1: OFFSETS (first values), CONNECTIVITY (second values). */
        enum fin_value_type type;
        int is_bit, is_string;
        fin_scan_next(&r->scan, &next);
        FIN_TRY(read_type(r, "OFFSETS", &type, &is_bit, &is_string));
        if (is_string || !fin_value_is_int(type)) {
            status = fin_error(FIN_ERR_FORMAT, "%s: %s: %s OFFSETS must be integers", r->path,
                               place_of(r, &next, place, sizeof place), section);
            goto cleanup;
        }
        FIN_TRY(read_values(r, first, type, 1, "OFFSETS", &offsets));
        fin_token word;
        FIN_TRY(fin_scan_word(&r->scan, "CONNECTIVITY", &word));
        if (!fin_token_is(&word, "CONNECTIVITY")) {
            status = fin_error(FIN_ERR_FORMAT, "%s: %s: expected CONNECTIVITY after %s OFFSETS",
                               r->path, place_of(r, &word, place, sizeof place), section);
            goto cleanup;
        }
        FIN_TRY(read_type(r, "CONNECTIVITY", &type, &is_bit, &is_string));
        if (is_string || !fin_value_is_int(type)) {
            status = fin_error(FIN_ERR_FORMAT, "%s: %s: %s CONNECTIVITY must be integers",
                               r->path, place_of(r, &word, place, sizeof place), section);
            goto cleanup;
        }
        cells->binary = r->binary;
        cells->value_width = fin_value_size(type);
        cells->old_layout = 0;
        cells->data_pos = r->binary ? binary_data_pos(r) : r->scan.pos;
        cells->data_line = r->scan.line;
        FIN_TRY(read_values(r, second, type, 1, "CONNECTIVITY", &values));
        size_t n = first ? first - 1 : 0;
        cells->n = n;
        cells->offsets = fin_malloc((n + 1) * sizeof *cells->offsets);
        cells->connectivity = fin_malloc((second ? second : 1) * sizeof *cells->connectivity);
        if (!cells->offsets || !cells->connectivity) {
            status = fin_error(FIN_ERR_MEMORY, "%s: out of memory for %s", r->path, section);
            goto cleanup;
        }
        cells->offsets[0] = 0;
        for (size_t c = 0; c <= n && first; c++) {
            int64_t o;
            if (!as_id(offsets[c], &o) || o < (c ? cells->offsets[c - 1] : 0) ||
                (uint64_t)o > second || (c == 0 && o != 0) || (c == n && (uint64_t)o != second)) {
                status = fin_error(FIN_ERR_FORMAT,
                                   "%s: %s: %s OFFSETS value %zu (%.17g) is not a valid offset "
                                   "(non-decreasing from 0 to %zu)",
                                   r->path, place_of(r, &next, place, sizeof place), section, c,
                                   offsets[c], second);
                goto cleanup;
            }
            cells->offsets[c] = o;
        }
        for (size_t k = 0; k < second; k++)
            if (!as_id(values[k], &cells->connectivity[k])) {
                status = fin_error(FIN_ERR_FORMAT, "%s: %s: %s CONNECTIVITY value %zu is not an index",
                                   r->path, place_of(r, &word, place, sizeof place), section, k);
                goto cleanup;
            }
    } else {
        /* Old layout: n cells, each (count, ids), second values in all. */
        size_t n = first, size = second;
        cells->binary = r->binary;
        cells->value_width = 4;
        cells->old_layout = 1;
        cells->data_pos = r->binary ? binary_data_pos(r) : r->scan.pos;
        cells->data_line = r->scan.line;
        if (size < n) {
            status = fin_error(FIN_ERR_FORMAT, "%s: %s: %s: list size %zu is less than the %zu cells",
                               r->path, place_of(r, keyword, place, sizeof place), section, size, n);
            goto cleanup;
        }
        FIN_TRY(read_values(r, size, FIN_VALUE_INT32, 1, section, &values));
        cells->n = n;
        cells->offsets = fin_malloc((n + 1) * sizeof *cells->offsets);
        cells->connectivity = fin_malloc((size + 1) * sizeof *cells->connectivity);
        if (!cells->offsets || !cells->connectivity) {
            status = fin_error(FIN_ERR_MEMORY, "%s: out of memory for %s", r->path, section);
            goto cleanup;
        }
        size_t at = 0, used = 0;
        cells->offsets[0] = 0;
        for (size_t c = 0; c < n; c++) {
            int64_t count;
            if (at >= size || !as_id(values[at], &count) || count < 0 ||
                (uint64_t)count > size - at - 1) {
                status = fin_error(FIN_ERR_FORMAT,
                                   "%s: %s: %s cell %zu: bad point count (the list of %zu values "
                                   "ends before the %zu cells do)",
                                   r->path, place_of(r, keyword, place, sizeof place), section, c,
                                   size, n);
                goto cleanup;
            }
            at++;
            for (int64_t k = 0; k < count; k++, at++)
                if (!as_id(values[at], &cells->connectivity[used++])) {
                    status = fin_error(FIN_ERR_FORMAT, "%s: %s: %s cell %zu: value is not an index",
                                       r->path, place_of(r, keyword, place, sizeof place), section, c);
                    goto cleanup;
                }
            cells->offsets[c + 1] = (int64_t)used;
        }
        if (at != size) {
            status = fin_error(FIN_ERR_FORMAT,
                               "%s: %s: %s: the %zu cells use %zu values but the header says %zu",
                               r->path, place_of(r, keyword, place, sizeof place), section, n, at,
                               size);
            goto cleanup;
        }
    }
    skip_metadata(r);
cleanup:
    fin_free(values);
    fin_free(offsets);
    return status;
}

static int read_cell_types(legacy_reader *r, const fin_token *keyword)
{
    char place[48];
    if (r->cell_types)
        return fin_error(FIN_ERR_FORMAT, "%s: %s: second CELL_TYPES section", r->path,
                         place_of(r, keyword, place, sizeof place));
    FIN_CALL(read_count(r, "number of cell types", &r->n_cell_types));
    FIN_CALL(read_values(r, r->n_cell_types, FIN_VALUE_INT32, 1, "CELL_TYPES", &r->cell_types));
    return FIN_OK;
}

/* Name of the place of connectivity value @p index of a block (line or byte offset). */
static const char *cell_place(legacy_reader *r, const legacy_cells *cells, size_t cell,
                              size_t index, char *buffer, size_t size)
{
    size_t value = cells->old_layout ? index + cell + 1 : index;
    if (cells->binary) {
        snprintf(buffer, size, "byte offset %zu", cells->data_pos + value * cells->value_width);
        return buffer;
    }
    fin_scan s;
    fin_scan_init(&s, r->path, r->scan.data, r->scan.size);
    s.pos = cells->data_pos;
    s.line = cells->data_line;
    fin_token t = {0};
    for (size_t k = 0; k <= value; k++)
        if (!fin_scan_next(&s, &t))
            break;
    snprintf(buffer, size, "line %ld", t.line);
    return buffer;
}

/* Check every index of a block against the points, naming the line of a bad one. */
static int check_cells(legacy_reader *r, const legacy_cells *cells)
{
    char place[48];
    for (size_t c = 0; c < cells->n; c++)
        for (int64_t k = cells->offsets[c]; k < cells->offsets[c + 1]; k++) {
            int64_t id = cells->connectivity[k];
            if (id < 0 || (uint64_t)id >= r->n_points)
                return fin_error(FIN_ERR_INPUT,
                                 "%s: %s: %s cell %zu: point index %lld out of range [0, %zu)",
                                 r->path, cell_place(r, cells, c, (size_t)k, place, sizeof place),
                                 cells->section, c, (long long)id, r->n_points);
        }
    return FIN_OK;
}

static int read_section_header(legacy_reader *r, const fin_token *keyword, int section)
{
    char place[48];
    FIN_CALL(read_count(r, section == 1 ? "POINT_DATA count" : "CELL_DATA count",
                        &r->section_tuples));
    r->section = section;
    if (section == 1 && r->have_points && r->section_tuples != r->n_points)
        return fin_error(FIN_ERR_FORMAT, "%s: %s: POINT_DATA %zu but the file has %zu points",
                         r->path, place_of(r, keyword, place, sizeof place), r->section_tuples,
                         r->n_points);
    return FIN_OK;
}

/* One attribute keyword inside POINT_DATA / CELL_DATA. */
static int read_attribute_keyword(legacy_reader *r, const fin_token *keyword)
{
    char place[48], name[256];
    fin_token t;
    enum fin_value_type type;
    int is_bit = 0, is_string = 0;
    if (r->section == 0)
        return fin_error(FIN_ERR_FORMAT, "%s: %s: attribute before POINT_DATA or CELL_DATA",
                         r->path, place_of(r, keyword, place, sizeof place));
    if (fin_token_is(keyword, "LOOKUP_TABLE")) {
        size_t entries;
        FIN_CALL(fin_scan_word(&r->scan, "table name", &t));
        FIN_CALL(read_count(r, "table size", &entries));
        size_t count;
        FIN_CALL(fin_size_multiply(entries, 4, r->path, "LOOKUP_TABLE", &count));
        double *values;
        FIN_CALL(read_values(r, count, r->binary ? FIN_VALUE_UINT8 : FIN_VALUE_FLOAT64, 0,
                             "LOOKUP_TABLE", &values));
        fin_free(values);
        return FIN_OK;
    }
    FIN_CALL(fin_scan_word(&r->scan, "array name", &t));
    decode_name(&t, name, sizeof name);
    if (fin_token_is(keyword, "SCALARS")) {
        long header_line = keyword->line;
        FIN_CALL(read_type(r, name, &type, &is_bit, &is_string));
        int64_t components = 1;
        fin_token next;
        if (fin_scan_peek(&r->scan, &next) && next.line == header_line &&
            !fin_token_is(&next, "LOOKUP_TABLE"))
            FIN_CALL(fin_scan_int64(&r->scan, "number of components", 1, 4, &components));
        if (fin_scan_peek(&r->scan, &next) && fin_token_is(&next, "LOOKUP_TABLE")) {
            fin_scan_next(&r->scan, &next);
            FIN_CALL(fin_scan_word(&r->scan, "lookup table name", &next));
        }
        if (is_string)
            return skip_strings(r, r->section_tuples * (size_t)components, name);
        return read_attribute(r, name, (int)components, type, is_bit, 1, keyword);
    }
    if (fin_token_is(keyword, "COLOR_SCALARS")) {
        int64_t components;
        FIN_CALL(fin_scan_int64(&r->scan, "number of components", 1, 4, &components));
        return read_attribute(r, name, (int)components,
                              r->binary ? FIN_VALUE_UINT8 : FIN_VALUE_FLOAT64, 0, 0, keyword);
    }
    int components = 0, is_vector = 0;
    if (fin_token_is(keyword, "VECTORS") || fin_token_is(keyword, "NORMALS")) {
        components = 3;
        is_vector = 1;
    } else if (fin_token_is(keyword, "TENSORS")) {
        components = 9;
    } else if (fin_token_is(keyword, "TENSORS6")) {
        components = 6;
    } else if (fin_token_is(keyword, "GLOBAL_IDS") || fin_token_is(keyword, "PEDIGREE_IDS")) {
        components = 1;
    } else if (fin_token_is(keyword, "TEXTURE_COORDINATES")) {
        int64_t dim;
        FIN_CALL(fin_scan_int64(&r->scan, "texture dimension", 1, 3, &dim));
        components = (int)dim;
    }
    FIN_CALL(read_type(r, name, &type, &is_bit, &is_string));
    if (is_string)
        return skip_strings(r, r->section_tuples * (size_t)components, name);
    return read_attribute(r, name, components, type, is_bit, is_vector, keyword);
}

/* --- building the mesh ------------------------------------------------------------ */

static int add_block(fin_surface_builder *b, const legacy_cells *cells, size_t first_file_cell,
                     int strips)
{
    for (size_t c = 0; c < cells->n; c++) {
        const int64_t *ids = cells->connectivity + cells->offsets[c];
        size_t n = (size_t)(cells->offsets[c + 1] - cells->offsets[c]);
        if (strips)
            FIN_CALL(fin_surface_add_strip(b, ids, n, first_file_cell + c, "cell", (long)c));
        else
            FIN_CALL(fin_surface_add_polygon(b, ids, n, first_file_cell + c, "cell", (long)c));
    }
    return FIN_OK;
}

static int add_grid_cells(legacy_reader *r, fin_surface_builder *b)
{
    size_t skipped = 0;
    if (r->n_cell_types != r->cells.n)
        return fin_error(FIN_ERR_FORMAT, "%s: CELL_TYPES has %zu entries for %zu CELLS", r->path,
                         r->n_cell_types, r->cells.n);
    for (size_t c = 0; c < r->cells.n; c++) {
        const int64_t *ids = r->cells.connectivity + r->cells.offsets[c];
        size_t n = (size_t)(r->cells.offsets[c + 1] - r->cells.offsets[c]);
        int type = (int)r->cell_types[c];
        size_t want = type == 5 ? 3 : (type == 8 || type == 9) ? 4 : 0;
        if (want && n != want)
            return fin_error(FIN_ERR_FORMAT, "%s: CELLS cell %zu: type %d with %zu points", r->path,
                             c, type, n);
        if (type == 5 || type == 7 || type == 9) {
            FIN_CALL(fin_surface_add_polygon(b, ids, n, c, "cell", (long)c));
        } else if (type == 8) { /* pixel: corners 0 1 3 2 */
            int64_t quad[4] = {ids[0], ids[1], ids[3], ids[2]};
            FIN_CALL(fin_surface_add_polygon(b, quad, 4, c, "cell", (long)c));
        } else if (type == 6) {
            FIN_CALL(fin_surface_add_strip(b, ids, n, c, "cell", (long)c));
        } else {
            skipped++;
        }
    }
    if (skipped)
        fin_warning("%s: skipped %zu cells that are not triangles, quads or polygons", r->path,
                    skipped);
    return FIN_OK;
}

static int build_mesh(legacy_reader *r, fin_mesh **out)
{
    int status = FIN_OK;
    fin_mesh *mesh = NULL;
    fin_surface_builder b;
    fin_surface_builder_init(&b, r->path, NULL);
    size_t n_file_cells = 0;
    if (!r->have_points) {
        status = fin_error(FIN_ERR_FORMAT, "%s: no POINTS section", r->path);
        goto cleanup;
    }
    legacy_cells *blocks[] = {&r->verts, &r->lines, &r->polys, &r->strips, &r->cells};
    for (size_t i = 0; i < 5; i++)
        if (blocks[i]->present)
            FIN_TRY(check_cells(r, blocks[i]));
    FIN_TRY(fin_mesh_create(&mesh));
    FIN_TRY(fin_mesh_set_points(mesh, r->n_points, r->points));
    b.mesh = mesh;
    if (r->grid) {
        if (r->cells.present && !r->cell_types) {
            status = fin_error(FIN_ERR_FORMAT, "%s: CELLS without CELL_TYPES", r->path);
            goto cleanup;
        }
        FIN_TRY(add_grid_cells(r, &b));
        n_file_cells = r->cells.n;
    } else {
        size_t base = r->verts.n + r->lines.n;
        if (r->verts.n || r->lines.n)
            fin_verbose("%s: %zu VERTICES and %zu LINES cells ignored", r->path, r->verts.n,
                        r->lines.n);
        FIN_TRY(add_block(&b, &r->polys, base, 0));
        FIN_TRY(add_block(&b, &r->strips, base + r->polys.n, 1));
        n_file_cells = base + r->polys.n + r->strips.n;
    }
    fin_surface_builder_report(&b);
    FIN_TRY(fin_surface_set_input_space(mesh, r->ras == 1));
    if (r->ras == 1) {
        fin_raw_arrays_to_lps(&r->point_arrays);
        fin_raw_arrays_to_lps(&r->cell_arrays);
    }
    FIN_TRY(fin_raw_arrays_attach(mesh, &r->point_arrays, 0, NULL, 0, r->path));
    FIN_TRY(fin_raw_arrays_attach(mesh, &r->cell_arrays, 1, b.parent, n_file_cells, r->path));
    FIN_TRY(fin_mesh_validate(mesh, r->path));
    *out = mesh;
    mesh = NULL;
cleanup:
    fin_surface_builder_free(&b);
    fin_mesh_destroy(&mesh);
    return status;
}

static void free_cells(legacy_cells *cells)
{
    fin_free(cells->offsets);
    fin_free(cells->connectivity);
}

/* --- reading ---------------------------------------------------------------------- */

static int read_header(legacy_reader *r)
{
    const char *text;
    size_t length;
    char place[48];
    fin_scan_rest_of_line(&r->scan, &text, &length);
    if (length < 22 || strncmp(text, "# vtk DataFile Version", 22) != 0)
        return fin_error(FIN_ERR_FORMAT,
                         "%s: line 1: not a legacy VTK file (expected '# vtk DataFile Version')",
                         r->path);
    fin_scan_rest_of_line(&r->scan, &text, &length);
    r->ras = fin_space_tag(text, length);
    fin_token t;
    FIN_CALL(fin_scan_word(&r->scan, "ASCII or BINARY", &t));
    if (fin_token_is(&t, "BINARY"))
        r->binary = 1;
    else if (!fin_token_is(&t, "ASCII"))
        return fin_error(FIN_ERR_FORMAT, "%s: %s: expected ASCII or BINARY", r->path,
                         place_of(r, &t, place, sizeof place));
    FIN_CALL(fin_scan_word(&r->scan, "DATASET", &t));
    if (!fin_token_is(&t, "DATASET"))
        return fin_error(FIN_ERR_FORMAT, "%s: %s: expected DATASET", r->path,
                         place_of(r, &t, place, sizeof place));
    FIN_CALL(fin_scan_word(&r->scan, "data set type", &t));
    if (fin_token_is(&t, "UNSTRUCTURED_GRID"))
        r->grid = 1;
    else if (!fin_token_is(&t, "POLYDATA")) {
        char shown[40];
        fin_token_copy(&t, shown, sizeof shown);
        return fin_error(FIN_ERR_FORMAT,
                         "%s: %s: DATASET %s is not supported (POLYDATA or UNSTRUCTURED_GRID)",
                         r->path, place_of(r, &t, place, sizeof place), shown);
    }
    return FIN_OK;
}

static int read_body(legacy_reader *r)
{
    fin_token t;
    char place[48], shown[40];
    while (fin_scan_next(&r->scan, &t)) {
        if (fin_token_is(&t, "POINTS")) {
            FIN_CALL(read_points(r, &t));
        } else if (!r->grid && fin_token_is(&t, "POLYGONS")) {
            FIN_CALL(read_cells(r, &t, &r->polys, "POLYGONS"));
        } else if (!r->grid && fin_token_is(&t, "TRIANGLE_STRIPS")) {
            FIN_CALL(read_cells(r, &t, &r->strips, "TRIANGLE_STRIPS"));
        } else if (!r->grid && fin_token_is(&t, "VERTICES")) {
            FIN_CALL(read_cells(r, &t, &r->verts, "VERTICES"));
        } else if (!r->grid && fin_token_is(&t, "LINES")) {
            FIN_CALL(read_cells(r, &t, &r->lines, "LINES"));
        } else if (r->grid && fin_token_is(&t, "CELLS")) {
            FIN_CALL(read_cells(r, &t, &r->cells, "CELLS"));
        } else if (r->grid && fin_token_is(&t, "CELL_TYPES")) {
            FIN_CALL(read_cell_types(r, &t));
        } else if (fin_token_is(&t, "POINT_DATA")) {
            FIN_CALL(read_section_header(r, &t, 1));
        } else if (fin_token_is(&t, "CELL_DATA")) {
            FIN_CALL(read_section_header(r, &t, 2));
        } else if (fin_token_is(&t, "FIELD")) {
            FIN_CALL(read_field(r, &t));
        } else if (fin_token_is(&t, "METADATA")) {
            /* a METADATA block not right after data: skip it as well */
            r->scan.pos = t.offset;
            r->scan.line = t.line;
            skip_metadata(r);
        } else if (fin_token_is(&t, "SCALARS") || fin_token_is(&t, "COLOR_SCALARS") ||
                   fin_token_is(&t, "LOOKUP_TABLE") || fin_token_is(&t, "VECTORS") ||
                   fin_token_is(&t, "NORMALS") || fin_token_is(&t, "TENSORS") ||
                   fin_token_is(&t, "TENSORS6") || fin_token_is(&t, "TEXTURE_COORDINATES") ||
                   fin_token_is(&t, "GLOBAL_IDS") || fin_token_is(&t, "PEDIGREE_IDS")) {
            FIN_CALL(read_attribute_keyword(r, &t));
        } else {
            fin_token_copy(&t, shown, sizeof shown);
            for (char *c = shown; *c; c++)
                if ((unsigned char)*c < 32 || (unsigned char)*c > 126)
                    *c = '?';
            return fin_error(FIN_ERR_FORMAT, "%s: %s: unknown keyword '%s'", r->path,
                             place_of(r, &t, place, sizeof place), shown);
        }
    }
    return FIN_OK;
}

/**
 * Read a legacy .vtk file (POLYDATA or UNSTRUCTURED_GRID, ASCII or binary).
 * @param[in]  path  file name (named in every error)
 * @param[out] out   new validated mesh in LPS (NULL on failure); metadata "input_space"
 * @return FIN_OK, FIN_ERR_IO, FIN_ERR_FORMAT (malformed), FIN_ERR_INPUT (bad values), FIN_ERR_MEMORY
 */
int fin_vtk_legacy_read(const char *path, fin_mesh **out)
{
    int status = FIN_OK;
    char *data = NULL;
    size_t size = 0;
    legacy_reader r;
    memset(&r, 0, sizeof r);
    *out = NULL;
    r.path = path;
    FIN_TRY(fin_file_read_all(path, &data, &size));
    fin_scan_init(&r.scan, path, data, size);
    FIN_TRY(read_header(&r));
    FIN_TRY(read_body(&r));
    FIN_TRY(build_mesh(&r, out));
cleanup:
    fin_free(r.points);
    free_cells(&r.verts);
    free_cells(&r.lines);
    free_cells(&r.polys);
    free_cells(&r.strips);
    free_cells(&r.cells);
    fin_free(r.cell_types);
    fin_raw_array_list_clear(&r.point_arrays);
    fin_raw_array_list_clear(&r.cell_arrays);
    fin_free(data);
    return status;
}

/* --- writing ---------------------------------------------------------------------- */

/* Buffered big-endian output of binary values. */
typedef struct be_writer {
    FILE *stream;
    unsigned char buffer[8192];
    size_t used;
} be_writer;

static void be_flush(be_writer *w)
{
    if (w->used)
        fwrite(w->buffer, 1, w->used, w->stream);
    w->used = 0;
}

static void be_put(be_writer *w, uint64_t bits, size_t width)
{
    if (w->used + width > sizeof w->buffer)
        be_flush(w);
    for (size_t k = 0; k < width; k++)
        w->buffer[w->used + k] = (unsigned char)(bits >> (8 * (width - 1 - k)));
    w->used += width;
}

static void be_double(be_writer *w, double v)
{
    uint64_t bits;
    memcpy(&bits, &v, sizeof bits);
    be_put(w, bits, 8);
}

static void be_int(be_writer *w, int v)
{
    be_put(w, (uint64_t)(uint32_t)v, 4);
}

/* Write a name %XX-encoding spaces, '%' and non-printing bytes. */
static void write_name(FILE *stream, const char *name)
{
    for (const unsigned char *c = (const unsigned char *)name; *c; c++) {
        if (*c <= ' ' || *c > '~' || *c == '%')
            fprintf(stream, "%%%02X", *c);
        else
            fputc(*c, stream);
    }
}

/* x and y of a 3-component real value are negated in RAS output. */
static double out_value(const fin_array *a, size_t index, int ras)
{
    double v = a->reals[index];
    if (ras && a->components == 3 && index % 3 < 2)
        v = 0.0 - v; /* no -0 */
    return v;
}

static void write_arrays(FILE *stream, const fin_array_list *list, int binary, int ras)
{
    fprintf(stream, "FIELD FieldData %zu\n", list->count);
    for (size_t i = 0; i < list->count; i++) {
        const fin_array *a = list->items[i];
        size_t n = a->tuples * (size_t)a->components;
        write_name(stream, a->name);
        fprintf(stream, " %d %zu %s\n", a->components, a->tuples,
                a->type == FIN_ARRAY_INT ? "int" : "double");
        if (binary) {
            be_writer w = {.stream = stream, .used = 0};
            for (size_t k = 0; k < n; k++) {
                if (a->type == FIN_ARRAY_INT)
                    be_int(&w, a->ints[k]);
                else
                    be_double(&w, out_value(a, k, ras));
            }
            be_flush(&w);
            fputc('\n', stream);
            continue;
        }
        for (size_t t = 0; t < a->tuples; t++) {
            for (int k = 0; k < a->components; k++) {
                size_t index = t * (size_t)a->components + (size_t)k;
                if (a->type == FIN_ARRAY_INT)
                    fprintf(stream, k ? " %d" : "%d", a->ints[index]);
                else
                    fprintf(stream, k ? " %.17g" : "%.17g", out_value(a, index, ras));
            }
            fputc('\n', stream);
        }
    }
}

/**
 * Write @p mesh as legacy VTK 4.2 POLYDATA, atomically (no file on failure).
 * @param[in] space   FIN_SPACE_RAS negates x, y of points and 3-component real arrays
 * @param[in] binary  1 for BINARY (big-endian), 0 for ASCII (%.17g)
 * @return FIN_OK, FIN_ERR_INPUT (non-finite values, too large), FIN_ERR_IO
 */
int fin_vtk_legacy_write(const fin_mesh *mesh, const char *path, enum fin_space space, int binary)
{
    int ras = space == FIN_SPACE_RAS;
    fin_atomic_file file = {0};
    FIN_CALL(fin_mesh_validate(mesh, path));
    if (mesh->n_points > INT_MAX || (size_t)mesh->offsets[mesh->n_cells] + mesh->n_cells > INT_MAX)
        return fin_error(FIN_ERR_INPUT, "%s: mesh too large for a legacy VTK file", path);
    FIN_CALL(fin_atomic_open(path, &file));
    FILE *stream = file.stream;
    fprintf(stream, "# vtk DataFile Version 4.2\nFinesse surface SPACE=%s\n%s\nDATASET POLYDATA\n",
            ras ? "RAS" : "LPS", binary ? "BINARY" : "ASCII");
    fprintf(stream, "POINTS %zu double\n", mesh->n_points);
    be_writer w = {.stream = stream, .used = 0};
    for (size_t p = 0; p < mesh->n_points; p++) {
        double x = mesh->points[3 * p], y = mesh->points[3 * p + 1], z = mesh->points[3 * p + 2];
        if (ras) {
            x = 0.0 - x;
            y = 0.0 - y;
        }
        if (binary) {
            be_double(&w, x);
            be_double(&w, y);
            be_double(&w, z);
        } else {
            fprintf(stream, "%.17g %.17g %.17g\n", x, y, z);
        }
    }
    if (binary) {
        be_flush(&w);
        fputc('\n', stream);
    }
    size_t size = (size_t)mesh->offsets[mesh->n_cells] + mesh->n_cells;
    fprintf(stream, "POLYGONS %zu %zu\n", mesh->n_cells, size);
    for (size_t c = 0; c < mesh->n_cells; c++) {
        size_t n = fin_mesh_cell_size(mesh, c);
        const int64_t *ids = fin_mesh_cell_points(mesh, c);
        if (binary) {
            be_int(&w, (int)n);
            for (size_t k = 0; k < n; k++)
                be_int(&w, (int)ids[k]);
        } else {
            fprintf(stream, "%zu", n);
            for (size_t k = 0; k < n; k++)
                fprintf(stream, " %lld", (long long)ids[k]);
            fputc('\n', stream);
        }
    }
    if (binary) {
        be_flush(&w);
        fputc('\n', stream);
    }
    if (mesh->cell_data.count) {
        fprintf(stream, "CELL_DATA %zu\n", mesh->n_cells);
        write_arrays(stream, &mesh->cell_data, binary, ras);
    }
    if (mesh->point_data.count) {
        fprintf(stream, "POINT_DATA %zu\n", mesh->n_points);
        write_arrays(stream, &mesh->point_data, binary, ras);
    }
    if (mesh->node_sets.count || mesh->cell_sets.count)
        fin_verbose("%s: node and cell sets are not written to legacy VTK", path);
    return fin_atomic_commit(&file);
}
