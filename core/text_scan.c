/* text_scan.c: tokenizer, value decoding, raw arrays and the polygon builder
 * shared by the surface readers (see text_scan.h for the conventions).
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#include "text_scan.h"

#include "log.h"

#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

/* --- 1. the tokenizer ------------------------------------------------------ */

static int is_space(char c)
{
    return c == ' ' || c == '\n' || c == '\t' || c == '\r' || c == '\f' || c == '\v';
}

void fin_scan_init(fin_scan *scan, const char *path, const char *data, size_t size)
{
    scan->path = path;
    scan->data = data;
    scan->size = size;
    scan->pos = 0;
    scan->line = 1;
    scan->binary_seen = 0;
}

static void skip_space(fin_scan *scan)
{
    const char *data = scan->data;
    size_t pos = scan->pos, size = scan->size;
    long line = scan->line;
    while (pos < size && is_space(data[pos])) {
        if (data[pos] == '\n')
            line++;
        pos++;
    }
    scan->pos = pos;
    scan->line = line;
}

int fin_scan_next(fin_scan *scan, fin_token *token)
{
    skip_space(scan);
    token->text = scan->data + scan->pos;
    token->line = scan->line;
    token->offset = scan->pos;
    size_t start = scan->pos;
    while (scan->pos < scan->size && !is_space(scan->data[scan->pos]))
        scan->pos++;
    token->length = scan->pos - start;
    return token->length > 0;
}

int fin_scan_peek(fin_scan *scan, fin_token *token)
{
    fin_scan saved = *scan;
    int found = fin_scan_next(scan, token);
    *scan = saved;
    return found;
}

void fin_scan_rest_of_line(fin_scan *scan, const char **text, size_t *length)
{
    size_t start = scan->pos;
    while (scan->pos < scan->size && scan->data[scan->pos] != '\n')
        scan->pos++;
    size_t end = scan->pos;
    if (end > start && scan->data[end - 1] == '\r')
        end--;
    *text = scan->data + start;
    *length = end - start;
    if (scan->pos < scan->size) {
        scan->pos++;
        scan->line++;
    }
}

void fin_scan_skip_line(fin_scan *scan)
{
    const char *text;
    size_t length;
    fin_scan_rest_of_line(scan, &text, &length);
}

int fin_token_is(const fin_token *token, const char *word)
{
    size_t n = strlen(word);
    return token->length == n && strncasecmp(token->text, word, n) == 0;
}

void fin_token_copy(const fin_token *token, char *buffer, size_t size)
{
    size_t n = token->length < size - 1 ? token->length : size - 1;
    memcpy(buffer, token->text, n);
    buffer[n] = '\0';
}

const char *fin_scan_place(const fin_scan *scan, const fin_token *token, char *buffer, size_t size)
{
    if (scan->binary_seen)
        snprintf(buffer, size, "byte offset %zu", token->offset);
    else
        snprintf(buffer, size, "line %ld", token->line);
    return buffer;
}

const char *fin_scan_here(const fin_scan *scan, char *buffer, size_t size)
{
    if (scan->binary_seen)
        snprintf(buffer, size, "byte offset %zu", scan->pos);
    else
        snprintf(buffer, size, "line %ld", scan->line);
    return buffer;
}

/* @p text[0, length) NUL-terminated in @p buffer; 0 when it is empty or does not fit. */
static int copy_token(const char *text, size_t length, char *buffer, size_t size)
{
    if (length == 0 || length >= size)
        return 0;
    memcpy(buffer, text, length);
    buffer[length] = '\0';
    return 1;
}

int fin_parse_double(const char *text, size_t length, double *value)
{
    char buffer[80];
    if (!copy_token(text, length, buffer, sizeof buffer))
        return 0;
    char *end;
    *value = strtod(buffer, &end);
    return end == buffer + length;
}

int fin_parse_int64(const char *text, size_t length, int64_t *value)
{
    char buffer[32];
    if (!copy_token(text, length, buffer, sizeof buffer))
        return 0;
    char *end;
    long long parsed = strtoll(buffer, &end, 10);
    if (end != buffer + length || parsed == LLONG_MAX || parsed == LLONG_MIN)
        return 0;
    *value = (int64_t)parsed;
    return 1;
}

/* Shown text of a token for messages: at most 40 characters. */
static void token_excerpt(const fin_token *token, char *buffer, size_t size)
{
    fin_token t = *token;
    if (t.length > 40)
        t.length = 40;
    fin_token_copy(&t, buffer, size);
    for (char *c = buffer; *c; c++)
        if ((unsigned char)*c < 32 || (unsigned char)*c > 126)
            *c = '?';
}

int fin_scan_word(fin_scan *scan, const char *what, fin_token *token)
{
    char place[48];
    if (!fin_scan_next(scan, token))
        return fin_error(FIN_ERR_FORMAT, "%s: %s: unexpected end of file, expected %s", scan->path,
                         fin_scan_here(scan, place, sizeof place), what);
    return FIN_OK;
}

int fin_scan_double(fin_scan *scan, const char *what, double *value)
{
    fin_token token;
    char place[48], shown[48];
    FIN_CALL(fin_scan_word(scan, what, &token));
    if (!fin_parse_double(token.text, token.length, value)) {
        token_excerpt(&token, shown, sizeof shown);
        return fin_error(FIN_ERR_FORMAT, "%s: %s: expected %s, found '%s'", scan->path,
                         fin_scan_place(scan, &token, place, sizeof place), what, shown);
    }
    return FIN_OK;
}

int fin_scan_int64(fin_scan *scan, const char *what, int64_t low, int64_t high, int64_t *value)
{
    fin_token token;
    char place[48], shown[48];
    FIN_CALL(fin_scan_word(scan, what, &token));
    if (!fin_parse_int64(token.text, token.length, value)) {
        token_excerpt(&token, shown, sizeof shown);
        return fin_error(FIN_ERR_FORMAT, "%s: %s: expected %s (an integer), found '%s'", scan->path,
                         fin_scan_place(scan, &token, place, sizeof place), what, shown);
    }
    if (*value < low || *value > high)
        return fin_error(FIN_ERR_FORMAT, "%s: %s: %s %lld out of range [%lld, %lld]", scan->path,
                         fin_scan_place(scan, &token, place, sizeof place), what,
                         (long long)*value, (long long)low, (long long)high);
    return FIN_OK;
}

int fin_scan_doubles(fin_scan *scan, size_t count, double *values, int finite, const char *what)
{
    char place[48], shown[48];
    const char *data = scan->data;
    for (size_t i = 0; i < count; i++) {
        skip_space(scan);
        if (scan->pos >= scan->size)
            return fin_error(FIN_ERR_FORMAT,
                             "%s: %s: unexpected end of file in %s: %zu of %zu values read",
                             scan->path, fin_scan_here(scan, place, sizeof place), what, i, count);
        const char *start = data + scan->pos;
        char *end;
        double v = strtod(start, &end);
        size_t used = (size_t)(end - start);
        if (used == 0 || scan->pos + used > scan->size ||
            (scan->pos + used < scan->size && !is_space(*end))) {
            fin_token token;
            fin_scan_peek(scan, &token);
            token_excerpt(&token, shown, sizeof shown);
            return fin_error(FIN_ERR_FORMAT, "%s: %s: %s: value %zu is not a number: '%s'",
                             scan->path, fin_scan_here(scan, place, sizeof place), what, i, shown);
        }
        if (finite && !isfinite(v))
            return fin_error(FIN_ERR_INPUT, "%s: %s: %s: value %zu is not finite", scan->path,
                             fin_scan_here(scan, place, sizeof place), what, i);
        values[i] = v;
        scan->pos += used;
    }
    return FIN_OK;
}

int fin_scan_count_fits(const fin_scan *scan, size_t count, size_t bytes_each, const char *what)
{
    size_t left = scan->size - scan->pos;
    char place[48];
    /* Text values need bytes_each bytes except the last separator. */
    if (count > 0 && (count - 1 > left / bytes_each || (count - 1) * bytes_each + 1 > left))
        return fin_error(FIN_ERR_FORMAT,
                         "%s: %s: %s declares %zu values but only %zu bytes are left in the file",
                         scan->path, fin_scan_here(scan, place, sizeof place), what, count, left);
    return FIN_OK;
}

int fin_scan_bytes(fin_scan *scan, size_t length, const char *what, const unsigned char **bytes)
{
    char place[48];
    size_t left = scan->size - scan->pos;
    if (length > left)
        return fin_error(FIN_ERR_FORMAT,
                         "%s: %s: %s truncated: needs %zu bytes, only %zu left in the file",
                         scan->path, fin_scan_here(scan, place, sizeof place), what, length, left);
    *bytes = (const unsigned char *)scan->data + scan->pos;
    scan->pos += length;
    scan->binary_seen = 1;
    return FIN_OK;
}

/* --- 2. value types -------------------------------------------------------- */

size_t fin_value_size(enum fin_value_type type)
{
    switch (type) {
    case FIN_VALUE_INT8:
    case FIN_VALUE_UINT8:
        return 1;
    case FIN_VALUE_INT16:
    case FIN_VALUE_UINT16:
        return 2;
    case FIN_VALUE_INT32:
    case FIN_VALUE_UINT32:
    case FIN_VALUE_FLOAT32:
        return 4;
    case FIN_VALUE_INT64:
    case FIN_VALUE_UINT64:
    case FIN_VALUE_FLOAT64:
        return 8;
    case FIN_VALUE_NONE:
        break;
    }
    return 0;
}

int fin_value_is_int(enum fin_value_type type)
{
    return type != FIN_VALUE_NONE && type != FIN_VALUE_FLOAT32 && type != FIN_VALUE_FLOAT64;
}

static int host_is_big_endian(void)
{
    const uint16_t one = 1;
    unsigned char first;
    memcpy(&first, &one, 1);
    return first == 0;
}

/* One value of @p type from @p b (already in host byte order). */
static double value_at(const unsigned char *b, enum fin_value_type type)
{
    switch (type) {
    case FIN_VALUE_INT8: { int8_t v; memcpy(&v, b, 1); return (double)v; }
    case FIN_VALUE_UINT8: return (double)b[0];
    case FIN_VALUE_INT16: { int16_t v; memcpy(&v, b, 2); return (double)v; }
    case FIN_VALUE_UINT16: { uint16_t v; memcpy(&v, b, 2); return (double)v; }
    case FIN_VALUE_INT32: { int32_t v; memcpy(&v, b, 4); return (double)v; }
    case FIN_VALUE_UINT32: { uint32_t v; memcpy(&v, b, 4); return (double)v; }
    case FIN_VALUE_INT64: { int64_t v; memcpy(&v, b, 8); return (double)v; }
    case FIN_VALUE_UINT64: { uint64_t v; memcpy(&v, b, 8); return (double)v; }
    case FIN_VALUE_FLOAT32: { float v; memcpy(&v, b, 4); return (double)v; }
    case FIN_VALUE_FLOAT64: { double v; memcpy(&v, b, 8); return v; }
    case FIN_VALUE_NONE: break;
    }
    return 0.0;
}

void fin_value_decode(const unsigned char *bytes, size_t count, enum fin_value_type type,
                      int big_endian, double *values)
{
    size_t width = fin_value_size(type);
    int swap = (big_endian != 0) != host_is_big_endian();
    unsigned char b[8];
    for (size_t i = 0; i < count; i++) {
        const unsigned char *v = bytes + i * width;
        if (swap && width > 1) {
            for (size_t k = 0; k < width; k++)
                b[k] = v[width - 1 - k];
            v = b;
        }
        values[i] = value_at(v, type);
    }
}

int fin_size_multiply(size_t a, size_t b, const char *path, const char *what, size_t *product)
{
    if (b != 0 && a > SIZE_MAX / b)
        return fin_error(FIN_ERR_FORMAT, "%s: %s: size %zu x %zu overflows", path, what, a, b);
    *product = a * b;
    return FIN_OK;
}

/* --- 3. arrays as read ----------------------------------------------------- */

int fin_raw_array_create(const char *path, const char *name, int components, size_t tuples,
                         int is_int, fin_raw_array **out)
{
    *out = NULL;
    size_t values = 0, bytes = 0;
    if (components < 1)
        return fin_error(FIN_ERR_FORMAT, "%s: array %s: %d components", path, name, components);
    FIN_CALL(fin_size_multiply(tuples, (size_t)components, path, name, &values));
    FIN_CALL(fin_size_multiply(values, sizeof(double), path, name, &bytes));
    fin_raw_array *array = fin_calloc(1, sizeof *array);
    if (!array)
        return fin_error(FIN_ERR_MEMORY, "%s: out of memory for array %s", path, name);
    array->name = fin_strdup(name);
    array->values = fin_malloc(bytes);
    if (!array->name || !array->values) {
        fin_raw_array_destroy(&array);
        return fin_error(FIN_ERR_MEMORY, "%s: out of memory for array %s (%zu values)", path, name,
                         values);
    }
    array->components = components;
    array->tuples = tuples;
    array->is_int = is_int;
    *out = array;
    return FIN_OK;
}

void fin_raw_array_destroy(fin_raw_array **array)
{
    if (!array || !*array)
        return;
    fin_free((*array)->name);
    fin_free((*array)->values);
    fin_free(*array);
    *array = NULL;
}

int fin_raw_array_list_append(fin_raw_array_list *list, fin_raw_array **array)
{
    fin_raw_array **items = fin_realloc_array(list->items, list->count + 1, sizeof *items);
    if (!items) {
        fin_raw_array_destroy(array);
        return fin_error(FIN_ERR_MEMORY, "out of memory for the array list");
    }
    list->items = items;
    list->items[list->count++] = *array;
    *array = NULL;
    return FIN_OK;
}

void fin_raw_array_list_clear(fin_raw_array_list *list)
{
    for (size_t i = 0; i < list->count; i++)
        fin_raw_array_destroy(&list->items[i]);
    fin_free(list->items);
    list->items = NULL;
    list->count = 0;
}

/* 1 if every value is an integer that fits an int. */
static int fits_int(const fin_raw_array *raw)
{
    size_t n = raw->tuples * (size_t)raw->components;
    for (size_t i = 0; i < n; i++) {
        double v = raw->values[i];
        if (!(v >= (double)INT_MIN && v <= (double)INT_MAX) || v != floor(v))
            return 0;
    }
    return 1;
}

int fin_raw_arrays_attach(fin_mesh *mesh, const fin_raw_array_list *list, int cells,
                          const int64_t *parent, size_t n_file_cells, const char *path)
{
    const char *kind = cells ? "cell" : "point";
    for (size_t i = 0; i < list->count; i++) {
        const fin_raw_array *raw = list->items[i];
        size_t expected = cells ? n_file_cells : mesh->n_points;
        if (raw->tuples != expected)
            return fin_error(FIN_ERR_FORMAT, "%s: %s array %s has %zu tuples, expected %zu", path,
                             kind, raw->name, raw->tuples, expected);
        char unnamed[48];
        const char *name = raw->name;
        if (name[0] == '\0') {
            snprintf(unnamed, sizeof unnamed, "unnamed_%s_array_%zu", kind, i);
            fin_verbose("%s: a %s array without a name is called %s", path, kind, unnamed);
            name = unnamed;
        }
        int as_int = raw->is_int && fits_int(raw);
        if (raw->is_int && !as_int)
            fin_verbose("%s: integer %s array %s has values beyond int: kept as real", path, kind,
                        raw->name);
        enum fin_array_type type = as_int ? FIN_ARRAY_INT : FIN_ARRAY_REAL;
        fin_array *array;
        size_t nc = (size_t)raw->components;
        if (cells)
            FIN_CALL(fin_mesh_add_cell_array(mesh, name, type, raw->components, &array));
        else
            FIN_CALL(fin_mesh_add_point_array(mesh, name, type, raw->components, &array));
        for (size_t t = 0; t < array->tuples; t++) {
            size_t from = cells ? (size_t)parent[t] : t;
            const double *v = raw->values + from * nc;
            if (as_int)
                for (size_t k = 0; k < nc; k++)
                    array->ints[t * nc + k] = (int)v[k];
            else
                memcpy(array->reals + t * nc, v, nc * sizeof *v);
        }
    }
    return FIN_OK;
}

/* --- 4. polygons into cells ----------------------------------------------- */

void fin_surface_builder_init(fin_surface_builder *builder, const char *path, fin_mesh *mesh)
{
    memset(builder, 0, sizeof *builder);
    builder->path = path;
    builder->mesh = mesh;
}

void fin_surface_builder_free(fin_surface_builder *builder)
{
    fin_free(builder->parent);
    fin_free(builder->scratch);
    builder->parent = NULL;
    builder->scratch = NULL;
    builder->parent_capacity = builder->scratch_capacity = 0;
}

static int builder_push(fin_surface_builder *builder, enum fin_cell_type type, const int64_t *ids,
                        size_t file_cell)
{
    fin_mesh *mesh = builder->mesh;
    if (mesh->n_cells + 1 > builder->parent_capacity) {
        size_t capacity = builder->parent_capacity ? 2 * builder->parent_capacity : 256;
        int64_t *grown = fin_realloc_array(builder->parent, capacity, sizeof *grown);
        if (!grown)
            return fin_error(FIN_ERR_MEMORY, "%s: out of memory for %zu cells", builder->path,
                             capacity);
        builder->parent = grown;
        builder->parent_capacity = capacity;
    }
    FIN_CALL(fin_mesh_add_cell(mesh, type, type == FIN_CELL_TRIANGLE ? 3 : 4, ids));
    builder->parent[mesh->n_cells - 1] = (int64_t)file_cell;
    return FIN_OK;
}

static int check_ids(fin_surface_builder *builder, const int64_t *ids, size_t n, const char *label,
                     long number)
{
    size_t n_points = builder->mesh->n_points;
    for (size_t k = 0; k < n; k++)
        if (ids[k] < 0 || (uint64_t)ids[k] >= n_points)
            return fin_error(FIN_ERR_INPUT, "%s: %s %ld: point index %lld out of range [0, %zu)",
                             builder->path, label, number, (long long)ids[k], n_points);
    return FIN_OK;
}

static int distinct3(const int64_t *t)
{
    return t[0] != t[1] && t[1] != t[2] && t[0] != t[2];
}

int fin_surface_add_polygon(fin_surface_builder *builder, const int64_t *ids, size_t n,
                            size_t file_cell, const char *label, long number)
{
    if (n < 3) {
        builder->ignored++;
        return FIN_OK;
    }
    FIN_CALL(check_ids(builder, ids, n, label, number));
    if (n > builder->scratch_capacity) {
        int64_t *grown = fin_realloc_array(builder->scratch, n, sizeof *grown);
        if (!grown)
            return fin_error(FIN_ERR_MEMORY, "%s: out of memory for a polygon of %zu points",
                             builder->path, n);
        builder->scratch = grown;
        builder->scratch_capacity = n;
    }
    /* Drop repeated neighbours (cyclically). */
    int64_t *v = builder->scratch;
    size_t m = 0;
    for (size_t k = 0; k < n; k++)
        if (m == 0 || v[m - 1] != ids[k])
            v[m++] = ids[k];
    while (m > 1 && v[m - 1] == v[0])
        m--;
    if (m < 3) {
        builder->dropped++;
        return FIN_OK;
    }
    if (m == 3)
        return builder_push(builder, FIN_CELL_TRIANGLE, v, file_cell);
    if (m == 4) {
        if (v[0] == v[2] || v[1] == v[3]) {
            builder->dropped++;
            return FIN_OK;
        }
        return builder_push(builder, FIN_CELL_QUAD, v, file_cell);
    }
    for (size_t k = 1; k + 1 < m; k++) {
        int64_t t[3] = {v[0], v[k], v[k + 1]};
        if (!distinct3(t)) {
            builder->dropped++;
            continue;
        }
        FIN_CALL(builder_push(builder, FIN_CELL_TRIANGLE, t, file_cell));
    }
    return FIN_OK;
}

int fin_surface_add_strip(fin_surface_builder *builder, const int64_t *ids, size_t n,
                          size_t file_cell, const char *label, long number)
{
    if (n < 3) {
        builder->ignored++;
        return FIN_OK;
    }
    FIN_CALL(check_ids(builder, ids, n, label, number));
    for (size_t k = 0; k + 2 < n; k++) {
        int64_t t[3];
        if (k % 2 == 0) {
            t[0] = ids[k];
            t[1] = ids[k + 1];
        } else {
            t[0] = ids[k + 1];
            t[1] = ids[k];
        }
        t[2] = ids[k + 2];
        if (distinct3(t)) /* strips use degenerate triangles on purpose: no count */
            FIN_CALL(builder_push(builder, FIN_CELL_TRIANGLE, t, file_cell));
    }
    return FIN_OK;
}

void fin_surface_builder_report(const fin_surface_builder *builder)
{
    if (builder->dropped)
        fin_warning("%s: dropped %zu degenerate cells (repeated points)", builder->path,
                    builder->dropped);
    if (builder->ignored)
        fin_verbose("%s: ignored %zu polygons with fewer than 3 points", builder->path,
                    builder->ignored);
}

/* --- the frame ------------------------------------------------------------- */

int fin_space_tag(const char *text, size_t length)
{
    for (size_t i = 0; i + 9 <= length; i++) {
        if (memcmp(text + i, "SPACE=", 6) != 0)
            continue;
        if (strncasecmp(text + i + 6, "RAS", 3) == 0)
            return 1;
        if (strncasecmp(text + i + 6, "LPS", 3) == 0)
            return 0;
    }
    return -1;
}

int fin_surface_set_input_space(fin_mesh *mesh, int ras)
{
    if (ras)
        for (size_t p = 0; p < mesh->n_points; p++) {
            mesh->points[3 * p] = 0.0 - mesh->points[3 * p]; /* no -0 */
            mesh->points[3 * p + 1] = 0.0 - mesh->points[3 * p + 1];
        }
    json_t *value = json_string(ras ? "RAS" : "LPS");
    if (!value)
        return fin_error(FIN_ERR_MEMORY, "out of memory for metadata");
    return fin_mesh_set_metadata(mesh, "input_space", value);
}

void fin_raw_arrays_to_lps(fin_raw_array_list *list)
{
    for (size_t i = 0; i < list->count; i++) {
        fin_raw_array *a = list->items[i];
        if (!a->is_vector || a->components != 3 || a->is_int)
            continue;
        for (size_t t = 0; t < a->tuples; t++) {
            a->values[3 * t] = 0.0 - a->values[3 * t];
            a->values[3 * t + 1] = 0.0 - a->values[3 * t + 1];
        }
    }
}
