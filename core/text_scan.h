/* text_scan.h: the shared toolkit of the surface readers (vtk_legacy.c, vtp.c,
 * stl.c, ply.c).
 *
 * Four small pieces that every reader needs:
 *   1. fin_scan: a whitespace tokenizer over a whole file held in memory, with
 *      the line number of every token, that can also hand out raw bytes (the
 *      binary blocks of legacy .vtk files) and then go on with text.  Errors
 *      name the file and "line N" (or "byte offset N" once binary data has
 *      been passed, where line numbers mean nothing).
 *   2. Value types (int8 ... float64) with names, sizes, and decoding of
 *      little- or big-endian binary values into doubles (exact for every
 *      integer up to 2^53, which covers every index and tag we meet).
 *   3. fin_raw_array: a named array as read from a file (values as doubles,
 *      "was integer" and "is a vector" flags), converted on attachment to a
 *      mesh array: integer arrays become FIN_ARRAY_INT (when every value fits
 *      in an int), others FIN_ARRAY_REAL.
 *   4. fin_surface_builder: turns the polygons and strips of a file into
 *      mesh triangles and quads (a polygon with more than 4 vertices is
 *      fan-triangulated: (v0, vk, vk+1); a strip gives (v_k, v_k+1, v_k+2)
 *      with every odd triangle flipped to keep the orientation), checks the
 *      point indices, drops degenerate cells (repeated points) with one
 *      warning, and remembers for each mesh cell the file cell it came from,
 *      so that cell data can follow the split.
 *
 * The frame: a "SPACE=RAS" or "SPACE=LPS" tag (3D Slicer writes it into the
 * legacy .vtk title, the STL header and a PLY comment) names the frame; RAS
 * input is turned into the internal LPS frame by negating x and y of the
 * points and of every vector array (3 components, real).
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#ifndef FIN_TEXT_SCAN_H
#define FIN_TEXT_SCAN_H

#include "mesh.h"

#include <stddef.h>
#include <stdint.h>

/* --- 1. the tokenizer ------------------------------------------------------ */

typedef struct fin_scan {
    const char *path;  /**< file name for messages */
    const char *data;  /**< whole file, NUL-terminated */
    size_t size;       /**< bytes in data (without the NUL) */
    size_t pos;        /**< next byte to look at */
    long line;         /**< 1-based line of pos */
    int binary_seen;   /**< 1 once raw bytes were taken: places become byte offsets */
} fin_scan;

/** One whitespace-delimited token (points into the scanned data). */
typedef struct fin_token {
    const char *text;
    size_t length;
    long line;      /**< line where the token starts */
    size_t offset;  /**< byte offset of the token */
} fin_token;

/** Start scanning @p data (NUL-terminated, @p size bytes) of file @p path. */
void fin_scan_init(fin_scan *scan, const char *path, const char *data, size_t size);
/** Next token; 1 if there is one, 0 at end of data (token then empty). */
int fin_scan_next(fin_scan *scan, fin_token *token);
/** Next token without consuming it. */
int fin_scan_peek(fin_scan *scan, fin_token *token);
/** The rest of the current line (without the line end) and move past it. */
void fin_scan_rest_of_line(fin_scan *scan, const char **text, size_t *length);
/** Move just past the end of the current line (for binary data that follows it). */
void fin_scan_skip_line(fin_scan *scan);
/** 1 if the token equals @p word, ignoring case. */
int fin_token_is(const fin_token *token, const char *word);
/** Copy a token into @p buffer (NUL-terminated, cut to @p size - 1). */
void fin_token_copy(const fin_token *token, char *buffer, size_t size);
/** "line N" or "byte offset N" of a token, for messages. */
const char *fin_scan_place(const fin_scan *scan, const fin_token *token, char *buffer, size_t size);
/** Place of the scan position itself. */
const char *fin_scan_here(const fin_scan *scan, char *buffer, size_t size);

/** Next token as a double (error naming @p what and the line when missing or not a number). */
int fin_scan_double(fin_scan *scan, const char *what, double *value);
/** Next token as an integer in [@p low, @p high]. */
int fin_scan_int64(fin_scan *scan, const char *what, int64_t low, int64_t high, int64_t *value);
/** Next token, which must exist (error naming @p what at end of data). */
int fin_scan_word(fin_scan *scan, const char *what, fin_token *token);
/**
 * Read @p count numbers as text into @p values (caller checked the count
 * against the bytes left with fin_scan_count_fits).  Each must be finite
 * when @p finite is set.
 */
int fin_scan_doubles(fin_scan *scan, size_t count, double *values, int finite, const char *what);
/**
 * 1 if @p count values of at least @p bytes_each bytes (text: 2, a digit and
 * a separator) can still be in the data; else an error naming @p what.
 */
int fin_scan_count_fits(const fin_scan *scan, size_t count, size_t bytes_each, const char *what);
/** Take @p length raw bytes at the position (error if the data is shorter). */
int fin_scan_bytes(fin_scan *scan, size_t length, const char *what, const unsigned char **bytes);

/** Parse a whole token as a double / integer; 1 on success. */
int fin_parse_double(const char *text, size_t length, double *value);
int fin_parse_int64(const char *text, size_t length, int64_t *value);

/* --- 2. value types -------------------------------------------------------- */

enum fin_value_type {
    FIN_VALUE_NONE = 0,
    FIN_VALUE_INT8,
    FIN_VALUE_UINT8,
    FIN_VALUE_INT16,
    FIN_VALUE_UINT16,
    FIN_VALUE_INT32,
    FIN_VALUE_UINT32,
    FIN_VALUE_INT64,
    FIN_VALUE_UINT64,
    FIN_VALUE_FLOAT32,
    FIN_VALUE_FLOAT64
};

/** Bytes per value (0 for FIN_VALUE_NONE). */
size_t fin_value_size(enum fin_value_type type);
/** 1 for the integer types. */
int fin_value_is_int(enum fin_value_type type);
/**
 * Decode @p count binary values of @p type (big-endian if @p big_endian) from
 * @p bytes into doubles.
 */
void fin_value_decode(const unsigned char *bytes, size_t count, enum fin_value_type type,
                      int big_endian, double *values);

/** @p a * @p b, or an error naming @p path and @p what when it overflows size_t. */
int fin_size_multiply(size_t a, size_t b, const char *path, const char *what, size_t *product);

/* --- 3. arrays as read ----------------------------------------------------- */

typedef struct fin_raw_array {
    char *name;
    int components;
    size_t tuples;
    int is_int;     /**< stored as an integer type in the file */
    int is_vector;  /**< a direction (x, y flip between RAS and LPS) */
    double *values; /**< tuples*components values */
} fin_raw_array;

typedef struct fin_raw_array_list {
    size_t count;
    fin_raw_array **items;
} fin_raw_array_list;

/** Allocate an array of tuples*components values (overflow checked; errors name @p path). */
int fin_raw_array_create(const char *path, const char *name, int components, size_t tuples,
                         int is_int, fin_raw_array **out);
void fin_raw_array_destroy(fin_raw_array **array);
/** Append (takes ownership; on failure the array is destroyed and *array set to NULL). */
int fin_raw_array_list_append(fin_raw_array_list *list, fin_raw_array **array);
void fin_raw_array_list_clear(fin_raw_array_list *list);

/**
 * Add every array of @p list to @p mesh as point arrays (@p cells == 0;
 * tuples must equal n_points) or as cell arrays (the tuple of mesh cell c is
 * tuple parent[c] of the file; tuples must equal @p n_file_cells).  Arrays
 * whose tuple count is wrong are an error naming @p path and the array;
 * an array without a name is called "unnamed_<point|cell>_array_<k>".
 */
int fin_raw_arrays_attach(fin_mesh *mesh, const fin_raw_array_list *list, int cells,
                          const int64_t *parent, size_t n_file_cells, const char *path);

/* --- 4. polygons into cells ----------------------------------------------- */

typedef struct fin_surface_builder {
    const char *path;
    fin_mesh *mesh;          /**< receives the cells; points already set */
    int64_t *parent;         /**< file cell index of each mesh cell */
    size_t parent_capacity;
    int64_t *scratch;        /**< one polygon without repeated neighbours */
    size_t scratch_capacity;
    size_t dropped;          /**< degenerate cells (or parts) dropped */
    size_t ignored;          /**< cells with fewer than 3 points */
} fin_surface_builder;

/** Start building cells into @p mesh (whose points are set). */
void fin_surface_builder_init(fin_surface_builder *builder, const char *path, fin_mesh *mesh);
/** Free the parent map (the mesh is not touched). */
void fin_surface_builder_free(fin_surface_builder *builder);
/**
 * Add polygon @p ids[0..n) that was cell @p file_cell of the file; indices
 * out of range are an error naming the place (@p label @p number: "line", 12
 * or "cell", 7).
 */
int fin_surface_add_polygon(fin_surface_builder *builder, const int64_t *ids, size_t n,
                            size_t file_cell, const char *label, long number);
/** Add a triangle strip (split into triangles). */
int fin_surface_add_strip(fin_surface_builder *builder, const int64_t *ids, size_t n,
                          size_t file_cell, const char *label, long number);
/** Warn once about dropped cells (if any). */
void fin_surface_builder_report(const fin_surface_builder *builder);

/* --- the frame ------------------------------------------------------------- */

/** FIN_SPACE-like code of a "SPACE=RAS|LPS" tag in @p text: 1 RAS, 0 LPS, -1 none. */
int fin_space_tag(const char *text, size_t length);
/**
 * Record the frame in metadata "input_space" ("RAS" or "LPS") and, for RAS,
 * negate x and y of the points of @p mesh; call before attaching arrays and
 * convert those with fin_raw_arrays_to_lps.
 */
int fin_surface_set_input_space(fin_mesh *mesh, int ras);
/** Negate x and y of every vector array of @p list (RAS input). */
void fin_raw_arrays_to_lps(fin_raw_array_list *list);

#endif /* FIN_TEXT_SCAN_H */
