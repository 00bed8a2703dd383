/* stl.c: STL surfaces (.stl), ASCII and binary, reading and writing.
 *
 * Binary STL: an 80-byte header, a little-endian uint32 triangle count n,
 * then n records of 50 bytes (normal and three vertices as 12 float32, a
 * uint16 attribute).  Binary files may begin with "solid" as well, so a file
 * is taken as binary when its size is exactly 84 + 50 n (unless it starts
 * with "solid" and has only text bytes, count bytes 80-83 included, as an
 * ASCII file that happens to have that size would); otherwise it is ASCII:
 *     solid name
 *       facet normal nx ny nz
 *         outer loop
 *           vertex x y z      (three times; more are read as a polygon)
 *         endloop
 *       endfacet
 *     endsolid name
 * (several solids may follow each other).
 *
 * STL stores every triangle with its own copy of the vertices; the reader
 * merges vertices that are exactly equal (a hash table on the bit patterns
 * of the three coordinates, -0 taken as +0), so that the mesh is connected.
 * Facet normals are ignored (the mesh orientation is the vertex order).
 * 3D Slicer writes "SPACE=RAS|LPS" into the header or the solid line; RAS
 * input is converted to LPS.
 *
 * The writer splits quads along their 0-2 diagonal, computes unit facet
 * normals from the vertex order, and writes float32 (binary) or %.17g
 * coordinates (ASCII, so that a round trip is exact).  Arrays are not kept
 * (STL has none).
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#include "surface_io.h"

#include "fileio.h"
#include "log.h"
#include "text_scan.h"

#include <float.h>
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <strings.h>

/* --- merging vertices ------------------------------------------------------------ */

typedef struct vertex_pool {
    const char *path;
    double *xyz;          /* 3*count merged vertices */
    size_t count, capacity;
    int64_t *table;       /* open addressing: vertex index + 1, 0 = empty */
    size_t table_size;    /* power of two */
    int64_t *ids;         /* 3 per triangle (or polygon vertices), with sizes */
    size_t n_ids, ids_capacity;
    int64_t *sizes;       /* vertices per facet */
    size_t n_facets, facets_capacity;
} vertex_pool;

static uint64_t mix(uint64_t h)
{
    h ^= h >> 33;
    h *= 0xff51afd7ed558ccdULL;
    h ^= h >> 33;
    h *= 0xc4ceb9fe1a85ec53ULL;
    h ^= h >> 33;
    return h;
}

static uint64_t hash_point(const double *p)
{
    uint64_t h = 0x9e3779b97f4a7c15ULL, bits;
    for (int k = 0; k < 3; k++) {
        memcpy(&bits, &p[k], sizeof bits);
        h = mix(h ^ bits) + (uint64_t)k;
    }
    return h;
}

static int pool_rehash(vertex_pool *pool, size_t size)
{
    int64_t *table = fin_calloc(size, sizeof *table);
    if (!table)
        return fin_error(FIN_ERR_MEMORY, "%s: out of memory merging vertices", pool->path);
    for (size_t v = 0; v < pool->count; v++) {
        size_t slot = (size_t)hash_point(pool->xyz + 3 * v) & (size - 1);
        while (table[slot])
            slot = (slot + 1) & (size - 1);
        table[slot] = (int64_t)v + 1;
    }
    fin_free(pool->table);
    pool->table = table;
    pool->table_size = size;
    return FIN_OK;
}

/* Index of the vertex equal to p (added when new). */
static int pool_vertex(vertex_pool *pool, const double *in, int64_t *index)
{
    double p[3] = {in[0] + 0.0, in[1] + 0.0, in[2] + 0.0}; /* -0 -> +0 */
    if (2 * (pool->count + 1) > pool->table_size)
        FIN_CALL(pool_rehash(pool, pool->table_size ? 2 * pool->table_size : 1024));
    size_t mask = pool->table_size - 1;
    size_t slot = (size_t)hash_point(p) & mask;
    while (pool->table[slot]) {
        const double *q = pool->xyz + 3 * (pool->table[slot] - 1);
        if (memcmp(q, p, sizeof p) == 0) {
            *index = pool->table[slot] - 1;
            return FIN_OK;
        }
        slot = (slot + 1) & mask;
    }
    if (pool->count == pool->capacity) {
        size_t capacity = pool->capacity ? 2 * pool->capacity : 1024;
        double *grown = fin_realloc_array(pool->xyz, 3 * capacity, sizeof *grown);
        if (!grown)
            return fin_error(FIN_ERR_MEMORY, "%s: out of memory for %zu vertices", pool->path,
                             capacity);
        pool->xyz = grown;
        pool->capacity = capacity;
    }
    memcpy(pool->xyz + 3 * pool->count, p, sizeof p);
    pool->table[slot] = (int64_t)pool->count + 1;
    *index = (int64_t)pool->count++;
    return FIN_OK;
}

static int pool_add_id(vertex_pool *pool, int64_t id)
{
    if (pool->n_ids == pool->ids_capacity) {
        size_t capacity = pool->ids_capacity ? 2 * pool->ids_capacity : 3072;
        int64_t *grown = fin_realloc_array(pool->ids, capacity, sizeof *grown);
        if (!grown)
            return fin_error(FIN_ERR_MEMORY, "%s: out of memory for facets", pool->path);
        pool->ids = grown;
        pool->ids_capacity = capacity;
    }
    pool->ids[pool->n_ids++] = id;
    return FIN_OK;
}

static int pool_end_facet(vertex_pool *pool, size_t vertices)
{
    if (pool->n_facets == pool->facets_capacity) {
        size_t capacity = pool->facets_capacity ? 2 * pool->facets_capacity : 1024;
        int64_t *grown = fin_realloc_array(pool->sizes, capacity, sizeof *grown);
        if (!grown)
            return fin_error(FIN_ERR_MEMORY, "%s: out of memory for facets", pool->path);
        pool->sizes = grown;
        pool->facets_capacity = capacity;
    }
    pool->sizes[pool->n_facets++] = (int64_t)vertices;
    return FIN_OK;
}

static void pool_free(vertex_pool *pool)
{
    fin_free(pool->xyz);
    fin_free(pool->table);
    fin_free(pool->ids);
    fin_free(pool->sizes);
}

/* --- reading ------------------------------------------------------------------------ */

static uint32_t le32(const unsigned char *b)
{
    return (uint32_t)b[0] | (uint32_t)b[1] << 8 | (uint32_t)b[2] << 16 | (uint32_t)b[3] << 24;
}

static int read_binary(const char *path, const unsigned char *data, size_t n, vertex_pool *pool)
{
    double v[12];
    for (size_t f = 0; f < n; f++) {
        const unsigned char *record = data + 84 + 50 * f;
        fin_value_decode(record, 12, FIN_VALUE_FLOAT32, 0, v);
        for (int k = 3; k < 12; k++)
            if (!isfinite(v[k]))
                return fin_error(FIN_ERR_INPUT,
                                 "%s: triangle record %zu (byte offset %zu): vertex %d is not finite",
                                 path, f, (size_t)(84 + 50 * f), (k - 3) / 3);
        for (int k = 0; k < 3; k++) {
            int64_t id;
            FIN_CALL(pool_vertex(pool, v + 3 + 3 * k, &id));
            FIN_CALL(pool_add_id(pool, id));
        }
        FIN_CALL(pool_end_facet(pool, 3));
    }
    return FIN_OK;
}

/* Expect the keyword @p word next. */
static int expect(fin_scan *scan, const char *word, const char *context)
{
    fin_token t;
    char place[48], shown[40];
    FIN_CALL(fin_scan_word(scan, word, &t));
    if (!fin_token_is(&t, word)) {
        fin_token_copy(&t, shown, sizeof shown);
        for (char *c = shown; *c; c++)
            if ((unsigned char)*c < 32 || (unsigned char)*c > 126)
                *c = '?';
        return fin_error(FIN_ERR_FORMAT, "%s: %s: expected '%s'%s, found '%s'", scan->path,
                         fin_scan_place(scan, &t, place, sizeof place), word, context, shown);
    }
    return FIN_OK;
}

static int read_ascii(fin_scan *scan, vertex_pool *pool, int *space)
{
    fin_token t;
    char place[48];
    const char *text;
    size_t length;
    int solids = 0;
    while (fin_scan_next(scan, &t)) {
        if (!fin_token_is(&t, "solid"))
            return fin_error(FIN_ERR_FORMAT, "%s: %s: expected 'solid'", scan->path,
                             fin_scan_place(scan, &t, place, sizeof place));
        fin_scan_rest_of_line(scan, &text, &length);
        if (*space < 0)
            *space = fin_space_tag(text, length);
        solids++;
        for (;;) {
            FIN_CALL(fin_scan_word(scan, "'facet' or 'endsolid'", &t));
            if (fin_token_is(&t, "endsolid")) {
                fin_scan_rest_of_line(scan, &text, &length);
                break;
            }
            if (!fin_token_is(&t, "facet"))
                return fin_error(FIN_ERR_FORMAT, "%s: %s: expected 'facet' or 'endsolid'",
                                 scan->path, fin_scan_place(scan, &t, place, sizeof place));
            double normal;
            FIN_CALL(expect(scan, "normal", " after 'facet'"));
            for (int k = 0; k < 3; k++)
                FIN_CALL(fin_scan_double(scan, "facet normal component", &normal));
            FIN_CALL(expect(scan, "outer", ""));
            FIN_CALL(expect(scan, "loop", " after 'outer'"));
            size_t vertices = 0;
            for (;;) {
                FIN_CALL(fin_scan_word(scan, "'vertex' or 'endloop'", &t));
                if (fin_token_is(&t, "endloop"))
                    break;
                if (!fin_token_is(&t, "vertex"))
                    return fin_error(FIN_ERR_FORMAT, "%s: %s: expected 'vertex' or 'endloop'",
                                     scan->path, fin_scan_place(scan, &t, place, sizeof place));
                double p[3];
                FIN_CALL(fin_scan_doubles(scan, 3, p, 1, "vertex"));
                int64_t id;
                FIN_CALL(pool_vertex(pool, p, &id));
                FIN_CALL(pool_add_id(pool, id));
                vertices++;
            }
            if (vertices < 3)
                return fin_error(FIN_ERR_FORMAT, "%s: %s: facet %zu has %zu vertices", scan->path,
                                 fin_scan_place(scan, &t, place, sizeof place), pool->n_facets,
                                 vertices);
            FIN_CALL(pool_end_facet(pool, vertices));
            FIN_CALL(expect(scan, "endfacet", ""));
        }
    }
    if (!solids)
        return fin_error(FIN_ERR_FORMAT, "%s: empty file", scan->path);
    return FIN_OK;
}

/*
 * 1 if the first bytes after the header look like binary data, not text:
 * float data nearly always holds zero or control bytes, text (even UTF-8) never.
 */
static int looks_binary(const unsigned char *data, size_t size)
{
    for (size_t i = 0; i < size && i < 1024; i++)
        if (data[i] == 0 || data[i] == 127 || (data[i] < 32 && data[i] != '\n' && data[i] != '\r' &&
                                               data[i] != '\t' && data[i] != '\f'))
            return 1;
    return 0;
}

/**
 * Read an ASCII or binary STL file, merging equal vertices.
 * @param[in]  path  file name (named in every error, with the line or record)
 * @param[out] out   new validated triangle (or quad) mesh in LPS; metadata "input_space"
 * @return FIN_OK, FIN_ERR_IO, FIN_ERR_FORMAT, FIN_ERR_INPUT, FIN_ERR_MEMORY
 */
int fin_stl_read(const char *path, fin_mesh **out)
{
    int status = FIN_OK;
    char *data = NULL;
    size_t size = 0;
    vertex_pool pool;
    fin_mesh *mesh = NULL;
    fin_surface_builder b;
    memset(&pool, 0, sizeof pool);
    fin_surface_builder_init(&b, path, NULL);
    *out = NULL;
    pool.path = path;
    FIN_TRY(fin_file_read_all(path, &data, &size));
    const unsigned char *bytes = (const unsigned char *)data;
    int space = -1;
    uint64_t declared = size >= 84 ? le32(bytes + 80) : 0;
    fin_scan scan;
    fin_scan_init(&scan, path, data, size);
    fin_token first;
    int starts_solid = fin_scan_peek(&scan, &first) && fin_token_is(&first, "solid");
    /* binary by its exact size, unless it starts with "solid" and is all text */
    int size_fits = size >= 84 && 84 + 50 * declared == size;
    if (size_fits && (!starts_solid || looks_binary(bytes + 84, size - 84) ||
                      looks_binary(bytes, 84))) {
        space = fin_space_tag(data, 80);
        FIN_TRY(read_binary(path, bytes, (size_t)declared, &pool));
    } else if (starts_solid && (size_fits || !(size >= 84 && looks_binary(bytes + 84, size - 84)))) {
        FIN_TRY(read_ascii(&scan, &pool, &space));
    } else if (size < 84) {
        status = fin_error(FIN_ERR_FORMAT,
                           "%s: not an STL file: no 'solid' and %zu bytes is less than the 84-byte "
                           "binary header",
                           path, size);
        goto cleanup;
    } else {
        status = fin_error(FIN_ERR_FORMAT,
                           "%s: binary STL header (byte offset 80) says %llu triangles, which need "
                           "%llu bytes, but the file has %zu (truncated or wrong count)",
                           path, (unsigned long long)declared,
                           (unsigned long long)(84 + 50 * declared), size);
        goto cleanup;
    }
    FIN_TRY(fin_mesh_create(&mesh));
    FIN_TRY(fin_mesh_set_points(mesh, pool.count, pool.xyz));
    b.mesh = mesh;
    size_t at = 0;
    for (size_t f = 0; f < pool.n_facets; f++) {
        FIN_TRY(fin_surface_add_polygon(&b, pool.ids + at, (size_t)pool.sizes[f], f, "facet",
                                        (long)f));
        at += (size_t)pool.sizes[f];
    }
    fin_surface_builder_report(&b);
    FIN_TRY(fin_surface_set_input_space(mesh, space == 1));
    FIN_TRY(fin_mesh_validate(mesh, path));
    fin_verbose("%s: %zu facets, %zu distinct vertices", path, pool.n_facets, pool.count);
    *out = mesh;
    mesh = NULL;
cleanup:
    fin_surface_builder_free(&b);
    fin_mesh_destroy(&mesh);
    pool_free(&pool);
    fin_free(data);
    return status;
}

/* --- writing ------------------------------------------------------------------------ */

static void put_le32(unsigned char *b, uint32_t v)
{
    for (int k = 0; k < 4; k++)
        b[k] = (unsigned char)(v >> (8 * k));
}

static void put_float(unsigned char *b, double v)
{
    float f = (float)v;
    uint32_t bits;
    memcpy(&bits, &f, sizeof bits);
    put_le32(b, bits);
}

/**
 * Write @p mesh as STL (quads split along 0-2), atomically; arrays are not kept.
 * @param[in] space   FIN_SPACE_RAS negates x and y
 * @param[in] binary  1 binary (float32), 0 ASCII (%.17g)
 * @return FIN_OK, FIN_ERR_INPUT (non-finite or beyond float32), FIN_ERR_IO, FIN_ERR_MEMORY
 */
int fin_stl_write(const fin_mesh *mesh, const char *path, enum fin_space space, int binary)
{
    int status = FIN_OK;
    int64_t *tri = NULL;
    size_t n_tri = 0;
    fin_atomic_file file = {0};
    int ras = space == FIN_SPACE_RAS;
    FIN_TRY(fin_mesh_validate(mesh, path));
    FIN_TRY(fin_mesh_triangulate(mesh, &tri, &n_tri, NULL));
    if (binary) {
        if (n_tri > UINT32_MAX) {
            status = fin_error(FIN_ERR_INPUT, "%s: %zu triangles are too many for binary STL",
                               path, n_tri);
            goto cleanup;
        }
        for (size_t p = 0; p < 3 * mesh->n_points; p++)
            if (fabs(mesh->points[p]) > (double)FLT_MAX) {
                status = fin_error(FIN_ERR_INPUT, "%s: point %zu does not fit in float32", path,
                                   p / 3);
                goto cleanup;
            }
    }
    if (mesh->point_data.count || mesh->cell_data.count)
        fin_verbose("%s: STL holds no arrays; point and cell data are not written", path);
    FIN_TRY(fin_atomic_open(path, &file));
    const char *title = ras ? "Finesse surface SPACE=RAS" : "Finesse surface SPACE=LPS";
    if (binary) {
        unsigned char header[84];
        memset(header, ' ', 80);
        memcpy(header, title, strlen(title));
        put_le32(header + 80, (uint32_t)n_tri);
        fwrite(header, 1, sizeof header, file.stream);
    } else {
        fprintf(file.stream, "solid %s\n", title);
    }
    for (size_t t = 0; t < n_tri; t++) {
        double v[3][3];
        for (int k = 0; k < 3; k++) {
            const double *p = mesh->points + 3 * tri[3 * t + (size_t)k];
            v[k][0] = ras ? 0.0 - p[0] : p[0];
            v[k][1] = ras ? 0.0 - p[1] : p[1];
            v[k][2] = p[2];
        }
        double a[3], c[3], n[3];
        for (int k = 0; k < 3; k++) {
            a[k] = v[1][k] - v[0][k];
            c[k] = v[2][k] - v[0][k];
        }
        n[0] = a[1] * c[2] - a[2] * c[1];
        n[1] = a[2] * c[0] - a[0] * c[2];
        n[2] = a[0] * c[1] - a[1] * c[0];
        double length = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        for (int k = 0; k < 3; k++)
            n[k] = length > 0 ? n[k] / length : 0.0;
        if (binary) {
            unsigned char record[50];
            for (int k = 0; k < 3; k++)
                put_float(record + 4 * k, n[k]);
            for (int j = 0; j < 3; j++)
                for (int k = 0; k < 3; k++)
                    put_float(record + 12 + 12 * j + 4 * k, v[j][k]);
            record[48] = record[49] = 0;
            fwrite(record, 1, sizeof record, file.stream);
        } else {
            fprintf(file.stream, "facet normal %.9g %.9g %.9g\n  outer loop\n", n[0], n[1], n[2]);
            for (int j = 0; j < 3; j++)
                fprintf(file.stream, "    vertex %.17g %.17g %.17g\n", v[j][0], v[j][1], v[j][2]);
            fprintf(file.stream, "  endloop\nendfacet\n");
        }
    }
    if (!binary)
        fprintf(file.stream, "endsolid %s\n", title);
    status = fin_atomic_commit(&file);
cleanup:
    fin_atomic_abort(&file);
    fin_free(tri);
    return status;
}
