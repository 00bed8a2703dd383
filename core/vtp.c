/* vtp.c: reading VTK XML PolyData files (.vtp).
 *
 * The format (VTK User's Guide, "VTK File Formats", XML part):
 *     <VTKFile type="PolyData" version="1.0" byte_order="LittleEndian|BigEndian"
 *              header_type="UInt32|UInt64" compressor="vtkZLibDataCompressor">
 *       <PolyData>
 *         <FieldData> <Array type="String" Name="SPACE" ...>  (3D Slicer: "RAS"/"LPS")
 *         <Piece NumberOfPoints= NumberOfVerts= NumberOfLines= NumberOfStrips= NumberOfPolys=>
 *           <PointData> <DataArray .../>... </PointData>  <CellData> ... </CellData>
 *           <Points> <DataArray NumberOfComponents="3" .../> </Points>
 *           <Polys> <DataArray Name="connectivity"/> <DataArray Name="offsets"/> </Polys>
 *           <Strips> ... </Strips>  (Verts, Lines: counted for cell data, not kept)
 *         </Piece>
 *       </PolyData>
 *       <AppendedData encoding="raw|base64"> _<bytes> </AppendedData>
 *     </VTKFile>
 * A DataArray has type (Int8 ... UInt64, Float32, Float64), Name,
 * NumberOfComponents and format:
 *   ascii     whitespace-separated numbers as the element text;
 *   binary    base64 element text;
 *   appended  at byte "offset" after the '_' of <AppendedData>.
 * Binary and appended data start with a header of header_type words:
 *   uncompressed  [number of bytes] then the bytes;
 *   compressed    [number of blocks, block size, size of the last block
 *                 (0: a full block), compressed size of each block] then the
 *                 zlib streams of the blocks, one after the other.
 * (For base64, header and data may be encoded separately; base64.c reads
 * through the padding in between.)  Offsets are end offsets (one per cell);
 * cell data run verts, lines, polys, strips.  Strings (type="String") are
 * bytes with a NUL after each string (ascii: their decimal codes).
 *
 * The XML scanner is our own and small: elements, attributes (with the five
 * entities and &#N;), comments, processing instructions; it stops at
 * <AppendedData>, whose raw content is not XML.  Every size taken from the
 * file (counts, header words, compressed sizes) is checked against the bytes
 * that are there before anything is allocated; decompressed sizes against
 * zlib's largest ratio (1032:1).  Errors name the file, the line of the
 * element and the DataArray.
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#include "surface_io.h"

#include "base64.h"
#include "fileio.h"
#include "log.h"
#include "text_scan.h"

#include <math.h>
#include <stdio.h>
#include <string.h>
#include <strings.h>
#include <zlib.h>

/* --- the XML scanner --------------------------------------------------------------- */

typedef struct xml_attr {
    const char *name;
    size_t name_length;
    const char *value;
    size_t value_length;
} xml_attr;

typedef struct xml_node {
    const char *name;
    size_t name_length;
    size_t first_attr, n_attrs;
    long parent, first_child, last_child, next_sibling;
    size_t start;          /* offset of '<' */
    size_t content_start;  /* after the start tag */
    size_t content_end;    /* at the end tag */
    size_t end;            /* after the final '>' (0 while open) */
} xml_node;

typedef struct xml_doc {
    const char *path;
    char *data;
    size_t size;
    xml_node *nodes;
    size_t n_nodes, nodes_capacity;
    xml_attr *attrs;
    size_t n_attrs, attrs_capacity;
    long appended;          /* node index of <AppendedData>, -1 if none */
    size_t appended_start;  /* first byte after '_' */
    size_t appended_end;    /* start of </AppendedData> (or end of file) */
    size_t cache_offset;    /* line_of: a known (offset, line) pair to count on from */
    long cache_line;
} xml_doc;

/* Line of byte @p offset (newlines are kept when comments are blanked). */
static long line_of(xml_doc *doc, size_t offset)
{
    if (offset > doc->size)
        offset = doc->size;
    if (offset < doc->cache_offset || doc->cache_line < 1) {
        doc->cache_offset = 0;
        doc->cache_line = 1;
    }
    long line = doc->cache_line;
    for (size_t i = doc->cache_offset; i < offset; i++)
        if (doc->data[i] == '\n')
            line++;
    doc->cache_offset = offset;
    doc->cache_line = line;
    return line;
}

/* Blank @p length bytes at @p start, keeping line ends (so lines still count right). */
static void blank(char *start, size_t length)
{
    for (size_t i = 0; i < length; i++)
        if (start[i] != '\n')
            start[i] = ' ';
}

static int xml_error(xml_doc *doc, size_t offset, const char *message)
{
    return fin_error(FIN_ERR_FORMAT, "%s: line %ld: %s", doc->path, line_of(doc, offset), message);
}

static int is_name_char(char c)
{
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
           c == '_' || c == '-' || c == '.' || c == ':';
}

static int is_blank(char c)
{
    return c == ' ' || c == '\n' || c == '\r' || c == '\t';
}

static int name_is(const char *name, size_t length, const char *word)
{
    return strlen(word) == length && memcmp(name, word, length) == 0;
}

/* Find @p word from @p from; offset of its start or SIZE_MAX. */
static size_t find(const xml_doc *doc, size_t from, const char *word)
{
    size_t n = strlen(word);
    for (size_t i = from; i + n <= doc->size; i++)
        if (doc->data[i] == word[0] && memcmp(doc->data + i, word, n) == 0)
            return i;
    return SIZE_MAX;
}

static int new_node(xml_doc *doc, long parent, long *index)
{
    if (doc->n_nodes == doc->nodes_capacity) {
        size_t capacity = doc->nodes_capacity ? 2 * doc->nodes_capacity : 64;
        xml_node *grown = fin_realloc_array(doc->nodes, capacity, sizeof *grown);
        if (!grown)
            return fin_error(FIN_ERR_MEMORY, "%s: out of memory for XML elements", doc->path);
        doc->nodes = grown;
        doc->nodes_capacity = capacity;
    }
    *index = (long)doc->n_nodes++;
    xml_node *node = &doc->nodes[*index];
    memset(node, 0, sizeof *node);
    node->parent = parent;
    node->first_child = node->last_child = node->next_sibling = -1;
    node->first_attr = doc->n_attrs;
    if (parent >= 0) {
        xml_node *p = &doc->nodes[parent];
        if (p->last_child >= 0)
            doc->nodes[p->last_child].next_sibling = *index;
        else
            p->first_child = *index;
        p->last_child = *index;
    }
    return FIN_OK;
}

static int new_attr(xml_doc *doc)
{
    if (doc->n_attrs == doc->attrs_capacity) {
        size_t capacity = doc->attrs_capacity ? 2 * doc->attrs_capacity : 128;
        xml_attr *grown = fin_realloc_array(doc->attrs, capacity, sizeof *grown);
        if (!grown)
            return fin_error(FIN_ERR_MEMORY, "%s: out of memory for XML attributes", doc->path);
        doc->attrs = grown;
        doc->attrs_capacity = capacity;
    }
    doc->n_attrs++;
    return FIN_OK;
}

/* Parse a start tag at pos ('<' then a name); sets *self_closing and moves pos after '>'. */
static int parse_start_tag(xml_doc *doc, size_t *pos, long parent, long *index, int *self_closing)
{
    const char *d = doc->data;
    size_t p = *pos + 1, start = *pos;
    size_t name_start = p;
    while (p < doc->size && is_name_char(d[p]))
        p++;
    if (p == name_start)
        return xml_error(doc, start, "'<' not followed by an element name");
    FIN_CALL(new_node(doc, parent, index));
    xml_node *node = &doc->nodes[*index];
    node->name = d + name_start;
    node->name_length = p - name_start;
    node->start = start;
    for (;;) {
        while (p < doc->size && is_blank(d[p]))
            p++;
        if (p >= doc->size)
            return xml_error(doc, start, "end of file inside a start tag");
        if (d[p] == '>') {
            *self_closing = 0;
            p++;
            break;
        }
        if (d[p] == '/' && p + 1 < doc->size && d[p + 1] == '>') {
            *self_closing = 1;
            p += 2;
            break;
        }
        size_t attr_start = p;
        while (p < doc->size && is_name_char(d[p]))
            p++;
        if (p == attr_start)
            return xml_error(doc, p, "bad character in a start tag");
        size_t attr_end = p;
        while (p < doc->size && is_blank(d[p]))
            p++;
        if (p >= doc->size || d[p] != '=')
            return xml_error(doc, attr_start, "attribute without '='");
        p++;
        while (p < doc->size && is_blank(d[p]))
            p++;
        if (p >= doc->size || (d[p] != '"' && d[p] != '\''))
            return xml_error(doc, attr_start, "attribute value not in quotes");
        char quote = d[p++];
        size_t value_start = p;
        while (p < doc->size && d[p] != quote)
            p++;
        if (p >= doc->size)
            return xml_error(doc, attr_start, "end of file inside an attribute value");
        FIN_CALL(new_attr(doc));
        xml_attr *attr = &doc->attrs[doc->n_attrs - 1];
        attr->name = d + attr_start;
        attr->name_length = attr_end - attr_start;
        attr->value = d + value_start;
        attr->value_length = p - value_start;
        doc->nodes[*index].n_attrs++;
        p++;
    }
    node = &doc->nodes[*index];
    node->content_start = node->content_end = p;
    if (*self_closing)
        node->end = p;
    *pos = p;
    return FIN_OK;
}

static const xml_attr *attr_get(const xml_doc *doc, long node, const char *name)
{
    const xml_node *n = &doc->nodes[node];
    for (size_t i = 0; i < n->n_attrs; i++) {
        const xml_attr *a = &doc->attrs[n->first_attr + i];
        if (name_is(a->name, a->name_length, name))
            return a;
    }
    return NULL;
}

/* Attribute value with entities decoded into @p buffer; "" when absent (returns 0). */
static int attr_text(const xml_doc *doc, long node, const char *name, char *buffer, size_t size)
{
    const xml_attr *a = attr_get(doc, node, name);
    buffer[0] = '\0';
    if (!a)
        return 0;
    size_t n = 0;
    for (size_t i = 0; i < a->value_length && n + 1 < size; i++) {
        char c = a->value[i];
        if (c == '&') {
            static const struct {
                const char *entity;
                char c;
            } entities[] = {{"&amp;", '&'}, {"&lt;", '<'}, {"&gt;", '>'}, {"&quot;", '"'},
                            {"&apos;", '\''}};
            int done = 0;
            for (size_t e = 0; e < 5 && !done; e++) {
                size_t len = strlen(entities[e].entity);
                if (i + len <= a->value_length && memcmp(a->value + i, entities[e].entity, len) == 0) {
                    buffer[n++] = entities[e].c;
                    i += len - 1;
                    done = 1;
                }
            }
            if (!done && i + 2 < a->value_length && a->value[i + 1] == '#') {
                unsigned long code = 0;
                size_t k = i + 2;
                while (k < a->value_length && a->value[k] >= '0' && a->value[k] <= '9')
                    code = code * 10 + (unsigned long)(a->value[k++] - '0');
                if (k < a->value_length && a->value[k] == ';' && code > 0 && code < 128) {
                    buffer[n++] = (char)code;
                    i = k;
                    done = 1;
                }
            }
            if (!done)
                buffer[n++] = c;
        } else {
            buffer[n++] = c;
        }
    }
    buffer[n] = '\0';
    return 1;
}

static int xml_parse(xml_doc *doc)
{
    const char *d = doc->data;
    size_t pos = 0;
    long current = -1;
    doc->appended = -1;
    while (pos < doc->size) {
        if (d[pos] != '<') {
            pos++;
            continue;
        }
        if (pos + 1 < doc->size && d[pos + 1] == '?') {
            size_t end = find(doc, pos, "?>");
            if (end == SIZE_MAX)
                return xml_error(doc, pos, "unterminated <? ... ?>");
            pos = end + 2;
            continue;
        }
        if (pos + 3 < doc->size && memcmp(d + pos, "<!--", 4) == 0) {
            size_t end = find(doc, pos + 4, "-->");
            if (end == SIZE_MAX)
                return xml_error(doc, pos, "unterminated comment");
            blank(doc->data + pos, end + 3 - pos); /* keeps element text clean */
            pos = end + 3;
            continue;
        }
        if (pos + 1 < doc->size && d[pos + 1] == '!') {
            if (pos + 8 < doc->size && memcmp(d + pos, "<![CDATA[", 9) == 0)
                return xml_error(doc, pos, "CDATA sections are not supported");
            size_t end = find(doc, pos, ">");
            if (end == SIZE_MAX)
                return xml_error(doc, pos, "unterminated <! ... >");
            pos = end + 1;
            continue;
        }
        if (pos + 1 < doc->size && d[pos + 1] == '/') {
            size_t p = pos + 2, name_start = p;
            while (p < doc->size && is_name_char(d[p]))
                p++;
            if (current < 0)
                return xml_error(doc, pos, "end tag without a start tag");
            xml_node *node = &doc->nodes[current];
            if (!(p - name_start == node->name_length &&
                  memcmp(d + name_start, node->name, node->name_length) == 0)) {
                char message[160];
                snprintf(message, sizeof message, "end tag </%.*s> does not close <%.*s> (line %ld)",
                         (int)(p - name_start > 40 ? 40 : p - name_start), d + name_start,
                         (int)(node->name_length > 40 ? 40 : node->name_length), node->name,
                         line_of(doc, node->start));
                return xml_error(doc, pos, message);
            }
            node->content_end = pos;
            size_t end = find(doc, p, ">");
            if (end == SIZE_MAX)
                return xml_error(doc, pos, "unterminated end tag");
            pos = end + 1;
            node->end = pos;
            current = node->parent;
            continue;
        }
        long index = -1;
        int self_closing = 0;
        FIN_CALL(parse_start_tag(doc, &pos, current, &index, &self_closing));
        xml_node *node = &doc->nodes[index];
        if (name_is(node->name, node->name_length, "AppendedData") && !self_closing) {
            size_t p = pos;
            while (p < doc->size && is_blank(d[p]))
                p++;
            if (p >= doc->size || d[p] != '_')
                return xml_error(doc, pos, "<AppendedData> content does not start with '_'");
            doc->appended = index;
            doc->appended_start = p + 1;
            doc->appended_end = doc->size;
            for (size_t i = doc->size; i > doc->appended_start + 14; i--)
                if (memcmp(d + i - 15, "</AppendedData>", 15) == 0) {
                    doc->appended_end = i - 15;
                    break;
                }
            return FIN_OK;
        }
        if (!self_closing)
            current = index;
    }
    if (current >= 0) {
        char message[120];
        snprintf(message, sizeof message, "end of file: <%.*s> is not closed",
                 (int)(doc->nodes[current].name_length > 40 ? 40 : doc->nodes[current].name_length),
                 doc->nodes[current].name);
        return xml_error(doc, doc->nodes[current].start, message);
    }
    return FIN_OK;
}

/* First child of @p node named @p name (-1 if none). */
static long child(const xml_doc *doc, long node, const char *name)
{
    for (long c = doc->nodes[node].first_child; c >= 0; c = doc->nodes[c].next_sibling)
        if (name_is(doc->nodes[c].name, doc->nodes[c].name_length, name))
            return c;
    return -1;
}

/* --- data arrays ---------------------------------------------------------------------- */

typedef struct vtp_reader {
    const char *path;
    xml_doc doc;
    int big_endian;
    size_t header_size;   /* 4 or 8 */
    int compressed;
} vtp_reader;

/* What a DataArray says about itself. */
typedef struct array_info {
    long node;
    char name[256];
    char label[300];            /* "DataArray 'name' (line N)" for messages */
    enum fin_value_type type;
    int is_string;
    int components;
} array_info;

static enum fin_value_type xml_type(const char *name)
{
    static const struct {
        const char *name;
        enum fin_value_type type;
    } table[] = {
        {"Int8", FIN_VALUE_INT8},       {"UInt8", FIN_VALUE_UINT8},     {"Int16", FIN_VALUE_INT16},
        {"UInt16", FIN_VALUE_UINT16},   {"Int32", FIN_VALUE_INT32},     {"UInt32", FIN_VALUE_UINT32},
        {"Int64", FIN_VALUE_INT64},     {"UInt64", FIN_VALUE_UINT64},   {"Float32", FIN_VALUE_FLOAT32},
        {"Float64", FIN_VALUE_FLOAT64}, {"Char", FIN_VALUE_INT8},       {"UChar", FIN_VALUE_UINT8},
    };
    for (size_t i = 0; i < sizeof table / sizeof table[0]; i++)
        if (strcmp(name, table[i].name) == 0)
            return table[i].type;
    return FIN_VALUE_NONE;
}

static int array_describe(vtp_reader *r, long node, array_info *info)
{
    char text[64];
    memset(info, 0, sizeof *info);
    info->node = node;
    attr_text(&r->doc, node, "Name", info->name, sizeof info->name);
    snprintf(info->label, sizeof info->label, "line %ld: DataArray '%s'",
             line_of(&r->doc, r->doc.nodes[node].start), info->name);
    attr_text(&r->doc, node, "type", text, sizeof text);
    info->is_string = strcmp(text, "String") == 0;
    info->type = info->is_string ? FIN_VALUE_UINT8 : xml_type(text);
    if (info->type == FIN_VALUE_NONE)
        return fin_error(FIN_ERR_FORMAT, "%s: %s: unknown type '%s'", r->path, info->label, text);
    info->components = 1;
    if (attr_text(&r->doc, node, "NumberOfComponents", text, sizeof text)) {
        int64_t c;
        if (!fin_parse_int64(text, strlen(text), &c) || c < 1 || c > 1024)
            return fin_error(FIN_ERR_FORMAT, "%s: %s: bad NumberOfComponents '%s'", r->path,
                             info->label, text);
        info->components = (int)c;
    }
    return FIN_OK;
}

/* Where binary bytes come from: raw appended bytes or a base64 stream. */
typedef struct byte_source {
    int base64;
    const unsigned char *raw;
    size_t raw_left;
    fin_base64_stream stream;
} byte_source;

static size_t source_left(const byte_source *s)
{
    return s->base64 ? fin_base64_bytes_left(&s->stream) : s->raw_left;
}

static int source_read(vtp_reader *r, byte_source *s, unsigned char *out, size_t n,
                       const array_info *info, const char *part)
{
    if (!s->base64) {
        if (n > s->raw_left)
            return fin_error(FIN_ERR_FORMAT, "%s: %s: %s truncated: needs %zu bytes, %zu left",
                             r->path, info->label, part, n, s->raw_left);
        memcpy(out, s->raw, n);
        s->raw += n;
        s->raw_left -= n;
        return FIN_OK;
    }
    size_t got;
    if (fin_base64_read(&s->stream, out, n, &got) != 0)
        return fin_error(FIN_ERR_FORMAT, "%s: %s: %s: bad base64 character '%c' at line %ld",
                         r->path, info->label, part,
                         (s->stream.text[s->stream.pos] >= 32 && s->stream.text[s->stream.pos] < 127)
                             ? s->stream.text[s->stream.pos]
                             : '?',
                         line_of(&r->doc, (size_t)(s->stream.text + s->stream.pos - r->doc.data)));
    if (got != n)
        return fin_error(FIN_ERR_FORMAT, "%s: %s: %s truncated: needs %zu bytes, base64 gave %zu",
                         r->path, info->label, part, n, got);
    return FIN_OK;
}

static int read_word(vtp_reader *r, byte_source *s, const array_info *info, const char *part,
                     uint64_t *word)
{
    unsigned char bytes[8];
    FIN_CALL(source_read(r, s, bytes, r->header_size, info, part));
    uint64_t u = 0;
    if (r->big_endian)
        for (size_t k = 0; k < r->header_size; k++)
            u = (u << 8) | bytes[k];
    else
        for (size_t k = r->header_size; k-- > 0;)
            u = (u << 8) | bytes[k];
    *word = u;
    return FIN_OK;
}

/* The payload bytes (header + data, possibly compressed) of a binary array. */
static int read_payload(vtp_reader *r, byte_source *s, const array_info *info,
                        uint64_t expected_bytes, unsigned char **bytes, size_t *n_bytes)
{
    int status = FIN_OK;
    uint64_t *sizes = NULL;
    unsigned char *out = NULL, *block = NULL;
    *bytes = NULL;
    *n_bytes = 0;
    if (!r->compressed) {
        uint64_t n;
        FIN_CALL(read_word(r, s, info, "header", &n));
        if (n > source_left(s))
            return fin_error(FIN_ERR_FORMAT,
                             "%s: %s: header says %llu bytes but only %zu are left in the file",
                             r->path, info->label, (unsigned long long)n, source_left(s));
        if (expected_bytes != UINT64_MAX && n != expected_bytes)
            return fin_error(FIN_ERR_FORMAT, "%s: %s: header says %llu bytes, expected %llu",
                             r->path, info->label, (unsigned long long)n,
                             (unsigned long long)expected_bytes);
        out = fin_malloc((size_t)n);
        if (!out)
            return fin_error(FIN_ERR_MEMORY, "%s: %s: out of memory", r->path, info->label);
        status = source_read(r, s, out, (size_t)n, info, "data");
        if (status != FIN_OK) {
            fin_free(out);
            return status;
        }
        *bytes = out;
        *n_bytes = (size_t)n;
        return FIN_OK;
    }
    uint64_t n_blocks, block_size, last_size;
    FIN_TRY(read_word(r, s, info, "compression header", &n_blocks));
    FIN_TRY(read_word(r, s, info, "compression header", &block_size));
    FIN_TRY(read_word(r, s, info, "compression header", &last_size));
    if (n_blocks > source_left(s) / r->header_size) {
        status = fin_error(FIN_ERR_FORMAT,
                           "%s: %s: compression header says %llu blocks, more than the file holds",
                           r->path, info->label, (unsigned long long)n_blocks);
        goto cleanup;
    }
    if (last_size > block_size) {
        status = fin_error(FIN_ERR_FORMAT, "%s: %s: last block size %llu exceeds block size %llu",
                           r->path, info->label, (unsigned long long)last_size,
                           (unsigned long long)block_size);
        goto cleanup;
    }
    sizes = fin_malloc((size_t)(n_blocks ? n_blocks : 1) * sizeof *sizes);
    if (!sizes) {
        status = fin_error(FIN_ERR_MEMORY, "%s: %s: out of memory", r->path, info->label);
        goto cleanup;
    }
    uint64_t compressed_total = 0, largest = 0, total = 0;
    for (uint64_t b = 0; b < n_blocks; b++) {
        FIN_TRY(read_word(r, s, info, "compression header", &sizes[b]));
        compressed_total += sizes[b];
        if (sizes[b] > largest)
            largest = sizes[b];
        if (compressed_total > source_left(s)) {
            status = fin_error(FIN_ERR_FORMAT,
                               "%s: %s: compressed sizes add up to more than the %zu bytes left",
                               r->path, info->label, source_left(s));
            goto cleanup;
        }
        uint64_t this_size = (b + 1 == n_blocks && last_size) ? last_size : block_size;
        /* zlib cannot expand more than 1032:1 */
        if (this_size > 1032 * sizes[b] + 64) {
            status = fin_error(FIN_ERR_FORMAT,
                               "%s: %s: block %llu claims %llu bytes from %llu compressed: "
                               "impossible for zlib",
                               r->path, info->label, (unsigned long long)b,
                               (unsigned long long)this_size, (unsigned long long)sizes[b]);
            goto cleanup;
        }
        total += this_size;
    }
    if (expected_bytes != UINT64_MAX && total != expected_bytes) {
        status = fin_error(FIN_ERR_FORMAT,
                           "%s: %s: compression header gives %llu bytes, expected %llu", r->path,
                           info->label, (unsigned long long)total,
                           (unsigned long long)expected_bytes);
        goto cleanup;
    }
    out = fin_malloc((size_t)total);
    block = fin_malloc((size_t)(largest ? largest : 1));
    if (!out || !block) {
        status = fin_error(FIN_ERR_MEMORY, "%s: %s: out of memory for %llu bytes", r->path,
                           info->label, (unsigned long long)total);
        goto cleanup;
    }
    size_t at = 0;
    for (uint64_t b = 0; b < n_blocks; b++) {
        uint64_t this_size = (b + 1 == n_blocks && last_size) ? last_size : block_size;
        FIN_TRY(source_read(r, s, block, (size_t)sizes[b], info, "compressed block"));
        uLongf length = (uLongf)this_size;
        int z = uncompress(out + at, &length, block, (uLong)sizes[b]);
        if (z != Z_OK || length != this_size) {
            status = fin_error(FIN_ERR_FORMAT, "%s: %s: block %llu: zlib: %s", r->path, info->label,
                               (unsigned long long)b,
                               z != Z_OK ? zError(z) : "block shorter than its header says");
            goto cleanup;
        }
        at += (size_t)this_size;
    }
    *bytes = out;
    *n_bytes = (size_t)total;
    out = NULL;
cleanup:
    fin_free(sizes);
    fin_free(block);
    fin_free(out);
    return status;
}

/*
 * Read the values of a DataArray: @p expected values when known (SIZE_MAX
 * otherwise), into *values (doubles), *count of them.
 */
static int read_array(vtp_reader *r, const array_info *info, size_t expected, double **values,
                      size_t *count)
{
    int status = FIN_OK;
    char format[32], text[64];
    unsigned char *bytes = NULL;
    *values = NULL;
    *count = 0;
    const xml_node *node = &r->doc.nodes[info->node];
    if (!attr_text(&r->doc, info->node, "format", format, sizeof format))
        strcpy(format, "ascii");
    size_t width = fin_value_size(info->type);
    if (strcmp(format, "ascii") == 0) {
        /* the text of the element, with child elements (InformationKey) blanked */
        for (long c = node->first_child; c >= 0; c = r->doc.nodes[c].next_sibling) {
            const xml_node *k = &r->doc.nodes[c];
            if (k->end > k->start && k->end <= node->content_end)
                blank(r->doc.data + k->start, k->end - k->start);
        }
        fin_scan scan;
        fin_scan_init(&scan, r->path, r->doc.data + node->content_start,
                      node->content_end - node->content_start);
        scan.line = line_of(&r->doc, node->content_start);
        size_t n = 0;
        fin_token t;
        fin_scan probe = scan;
        while (fin_scan_next(&probe, &t))
            n++;
        if (expected != SIZE_MAX && n != expected)
            return fin_error(FIN_ERR_FORMAT, "%s: %s: %zu values, expected %zu", r->path,
                             info->label, n, expected);
        double *v = fin_malloc((n ? n : 1) * sizeof *v);
        if (!v)
            return fin_error(FIN_ERR_MEMORY, "%s: %s: out of memory", r->path, info->label);
        status = fin_scan_doubles(&scan, n, v, 0, info->label);
        if (status != FIN_OK) {
            fin_free(v);
            return status;
        }
        *values = v;
        *count = n;
        return FIN_OK;
    }
    byte_source source;
    memset(&source, 0, sizeof source);
    if (strcmp(format, "binary") == 0) {
        source.base64 = 1;
        fin_base64_stream_init(&source.stream, r->doc.data + node->content_start,
                               node->content_end - node->content_start);
    } else if (strcmp(format, "appended") == 0) {
        int64_t offset;
        if (r->doc.appended < 0)
            return fin_error(FIN_ERR_FORMAT, "%s: %s: format appended but no <AppendedData>",
                             r->path, info->label);
        if (!attr_text(&r->doc, info->node, "offset", text, sizeof text) ||
            !fin_parse_int64(text, strlen(text), &offset) || offset < 0 ||
            (uint64_t)offset > r->doc.appended_end - r->doc.appended_start)
            return fin_error(FIN_ERR_FORMAT, "%s: %s: bad or missing offset '%s'", r->path,
                             info->label, text);
        char encoding[32];
        attr_text(&r->doc, r->doc.appended, "encoding", encoding, sizeof encoding);
        const char *start = r->doc.data + r->doc.appended_start + offset;
        size_t left = r->doc.appended_end - r->doc.appended_start - (size_t)offset;
        if (strcmp(encoding, "base64") == 0) {
            source.base64 = 1;
            fin_base64_stream_init(&source.stream, start, left);
        } else if (strcmp(encoding, "raw") == 0) {
            source.raw = (const unsigned char *)start;
            source.raw_left = left;
        } else {
            return fin_error(FIN_ERR_FORMAT, "%s: <AppendedData> encoding '%s' (raw or base64)",
                             r->path, encoding);
        }
    } else {
        return fin_error(FIN_ERR_FORMAT, "%s: %s: unknown format '%s'", r->path, info->label,
                         format);
    }
    size_t n_bytes;
    uint64_t expected_bytes = UINT64_MAX;
    if (expected != SIZE_MAX && expected <= UINT64_MAX / width)
        expected_bytes = (uint64_t)expected * width;
    FIN_CALL(read_payload(r, &source, info, expected_bytes, &bytes, &n_bytes));
    if (n_bytes % width != 0) {
        status = fin_error(FIN_ERR_FORMAT, "%s: %s: %zu bytes is not a whole number of values",
                           r->path, info->label, n_bytes);
        goto cleanup;
    }
    size_t n = n_bytes / width;
    if (expected != SIZE_MAX && n != expected) {
        status = fin_error(FIN_ERR_FORMAT, "%s: %s: %zu values, expected %zu", r->path, info->label,
                           n, expected);
        goto cleanup;
    }
    double *v = fin_malloc((n ? n : 1) * sizeof *v);
    if (!v) {
        status = fin_error(FIN_ERR_MEMORY, "%s: %s: out of memory", r->path, info->label);
        goto cleanup;
    }
    fin_value_decode(bytes, n, info->type, r->big_endian, v);
    *values = v;
    *count = n;
cleanup:
    fin_free(bytes);
    return status;
}

/* Read a numeric DataArray with @p tuples tuples as a raw array. */
static int read_raw(vtp_reader *r, long node, size_t tuples, fin_raw_array **out)
{
    array_info info;
    double *values = NULL;
    size_t count, expected;
    *out = NULL;
    FIN_CALL(array_describe(r, node, &info));
    FIN_CALL(fin_size_multiply(tuples, (size_t)info.components, r->path, info.label, &expected));
    FIN_CALL(read_array(r, &info, expected, &values, &count));
    int status = fin_raw_array_create(r->path, info.name, info.components, tuples,
                                      fin_value_is_int(info.type), out);
    if (status != FIN_OK) {
        fin_free(values);
        return status;
    }
    fin_free((*out)->values);
    (*out)->values = values;
    (*out)->is_vector = !(*out)->is_int && info.components == 3;
    return FIN_OK;
}

/* --- pieces -------------------------------------------------------------------------- */

typedef struct vtp_cells {
    size_t n;
    int64_t *offsets;       /* n + 1, starting at 0 */
    int64_t *connectivity;
    long line;
} vtp_cells;

typedef struct vtp_piece {
    size_t n_points;
    double *points;
    size_t n_verts, n_lines;
    vtp_cells polys, strips;
    fin_raw_array_list point_arrays, cell_arrays;
} vtp_piece;

static void piece_free(vtp_piece *p)
{
    fin_free(p->points);
    fin_free(p->polys.offsets);
    fin_free(p->polys.connectivity);
    fin_free(p->strips.offsets);
    fin_free(p->strips.connectivity);
    fin_raw_array_list_clear(&p->point_arrays);
    fin_raw_array_list_clear(&p->cell_arrays);
}

static int count_attr(vtp_reader *r, long node, const char *name, size_t *value)
{
    char text[64];
    int64_t v = 0;
    *value = 0;
    if (!attr_text(&r->doc, node, name, text, sizeof text))
        return FIN_OK;
    if (!fin_parse_int64(text, strlen(text), &v) || v < 0)
        return fin_error(FIN_ERR_FORMAT, "%s: line %ld: <Piece> %s='%s' is not a count", r->path,
                         line_of(&r->doc, r->doc.nodes[node].start), name, text);
    /* every point or cell takes at least a bit of the file (zlib: at most 1032:1) */
    if ((uint64_t)v / 1100 > r->doc.size)
        return fin_error(FIN_ERR_FORMAT,
                         "%s: line %ld: <Piece> %s=%lld is more than a %zu-byte file can hold",
                         r->path, line_of(&r->doc, r->doc.nodes[node].start), name, (long long)v,
                         r->doc.size);
    *value = (size_t)v;
    return FIN_OK;
}

static int as_index(double v, int64_t *id)
{
    if (!(v >= 0 && v <= 9.0e15) || v != floor(v))
        return 0;
    *id = (int64_t)v;
    return 1;
}

static int read_cells(vtp_reader *r, long section, size_t n, const char *section_name,
                      vtp_cells *cells)
{
    int status = FIN_OK;
    double *offsets = NULL, *connectivity = NULL;
    long c_node = -1, o_node = -1;
    char name[64];
    cells->line = line_of(&r->doc, r->doc.nodes[section].start);
    for (long c = r->doc.nodes[section].first_child; c >= 0; c = r->doc.nodes[c].next_sibling) {
        if (!name_is(r->doc.nodes[c].name, r->doc.nodes[c].name_length, "DataArray"))
            continue;
        attr_text(&r->doc, c, "Name", name, sizeof name);
        if (strcmp(name, "connectivity") == 0)
            c_node = c;
        else if (strcmp(name, "offsets") == 0)
            o_node = c;
    }
    if (c_node < 0 || o_node < 0)
        return fin_error(FIN_ERR_FORMAT, "%s: line %ld: <%s> needs DataArrays 'connectivity' and "
                         "'offsets'", r->path, cells->line, section_name);
    array_info oi, ci;
    size_t count;
    FIN_TRY(array_describe(r, o_node, &oi));
    FIN_TRY(array_describe(r, c_node, &ci));
    FIN_TRY(read_array(r, &oi, n, &offsets, &count));
    cells->n = n;
    cells->offsets = fin_malloc((n + 1) * sizeof *cells->offsets);
    if (!cells->offsets) {
        status = fin_error(FIN_ERR_MEMORY, "%s: out of memory for %s", r->path, section_name);
        goto cleanup;
    }
    cells->offsets[0] = 0;
    for (size_t k = 0; k < n; k++) {
        int64_t o;
        if (!as_index(offsets[k], &o) || o < cells->offsets[k]) {
            status = fin_error(FIN_ERR_FORMAT,
                               "%s: %s: value %zu (%.17g) is not a valid end offset "
                               "(non-decreasing, >= 0)",
                               r->path, oi.label, k, offsets[k]);
            goto cleanup;
        }
        cells->offsets[k + 1] = o;
    }
    FIN_TRY(read_array(r, &ci, (size_t)cells->offsets[n], &connectivity, &count));
    cells->connectivity = fin_malloc((count ? count : 1) * sizeof *cells->connectivity);
    if (!cells->connectivity) {
        status = fin_error(FIN_ERR_MEMORY, "%s: out of memory for %s", r->path, section_name);
        goto cleanup;
    }
    for (size_t k = 0; k < count; k++)
        if (!as_index(connectivity[k], &cells->connectivity[k])) {
            status = fin_error(FIN_ERR_FORMAT, "%s: %s: value %zu (%.17g) is not a point index",
                               r->path, ci.label, k, connectivity[k]);
            goto cleanup;
        }
cleanup:
    fin_free(offsets);
    fin_free(connectivity);
    return status;
}

static int read_data_section(vtp_reader *r, long section, size_t tuples, fin_raw_array_list *list)
{
    if (section < 0)
        return FIN_OK;
    for (long c = r->doc.nodes[section].first_child; c >= 0; c = r->doc.nodes[c].next_sibling) {
        const xml_node *node = &r->doc.nodes[c];
        if (!name_is(node->name, node->name_length, "DataArray") &&
            !name_is(node->name, node->name_length, "Array"))
            continue;
        char type[32], name[256];
        attr_text(&r->doc, c, "type", type, sizeof type);
        if (strcmp(type, "String") == 0) {
            attr_text(&r->doc, c, "Name", name, sizeof name);
            fin_verbose("%s: string array %s skipped", r->path, name);
            continue;
        }
        fin_raw_array *array;
        FIN_CALL(read_raw(r, c, tuples, &array));
        FIN_CALL(fin_raw_array_list_append(list, &array));
    }
    return FIN_OK;
}

static int read_piece(vtp_reader *r, long node, vtp_piece *p)
{
    size_t n_polys, n_strips;
    FIN_CALL(count_attr(r, node, "NumberOfPoints", &p->n_points));
    FIN_CALL(count_attr(r, node, "NumberOfVerts", &p->n_verts));
    FIN_CALL(count_attr(r, node, "NumberOfLines", &p->n_lines));
    FIN_CALL(count_attr(r, node, "NumberOfPolys", &n_polys));
    FIN_CALL(count_attr(r, node, "NumberOfStrips", &n_strips));
    long line = line_of(&r->doc, r->doc.nodes[node].start);
    if (p->n_points) {
        long points = child(&r->doc, node, "Points");
        long array = points >= 0 ? child(&r->doc, points, "DataArray") : -1;
        if (array < 0)
            return fin_error(FIN_ERR_FORMAT, "%s: line %ld: <Piece> without <Points><DataArray>",
                             r->path, line);
        array_info info;
        size_t count;
        FIN_CALL(array_describe(r, array, &info));
        if (info.components != 3)
            return fin_error(FIN_ERR_FORMAT, "%s: %s: points need 3 components, not %d", r->path,
                             info.label, info.components);
        FIN_CALL(read_array(r, &info, 3 * p->n_points, &p->points, &count));
        for (size_t k = 0; k < count; k++)
            if (!isfinite(p->points[k]))
                return fin_error(FIN_ERR_INPUT, "%s: %s: point %zu is not finite", r->path,
                                 info.label, k / 3);
    }
    if (n_polys) {
        long polys = child(&r->doc, node, "Polys");
        if (polys < 0)
            return fin_error(FIN_ERR_FORMAT, "%s: line %ld: NumberOfPolys=%zu but no <Polys>",
                             r->path, line, n_polys);
        FIN_CALL(read_cells(r, polys, n_polys, "Polys", &p->polys));
    }
    if (n_strips) {
        long strips = child(&r->doc, node, "Strips");
        if (strips < 0)
            return fin_error(FIN_ERR_FORMAT, "%s: line %ld: NumberOfStrips=%zu but no <Strips>",
                             r->path, line, n_strips);
        FIN_CALL(read_cells(r, strips, n_strips, "Strips", &p->strips));
    }
    if (p->n_verts || p->n_lines)
        fin_verbose("%s: line %ld: %zu verts and %zu lines ignored", r->path, line, p->n_verts,
                    p->n_lines);
    FIN_CALL(read_data_section(r, child(&r->doc, node, "PointData"), p->n_points,
                               &p->point_arrays));
    size_t n_cells = p->n_verts + p->n_lines + n_polys + n_strips;
    FIN_CALL(read_data_section(r, child(&r->doc, node, "CellData"), n_cells, &p->cell_arrays));
    return FIN_OK;
}

/* The SPACE string of <FieldData> (-1 when absent). */
static int read_space(vtp_reader *r, long field, int *space)
{
    *space = -1;
    if (field < 0)
        return FIN_OK;
    for (long c = r->doc.nodes[field].first_child; c >= 0; c = r->doc.nodes[c].next_sibling) {
        char name[64], type[32];
        attr_text(&r->doc, c, "Name", name, sizeof name);
        attr_text(&r->doc, c, "type", type, sizeof type);
        if (strcmp(name, "SPACE") != 0 || strcmp(type, "String") != 0)
            continue;
        array_info info;
        double *values = NULL;
        size_t count;
        FIN_CALL(array_describe(r, c, &info));
        FIN_CALL(read_array(r, &info, SIZE_MAX, &values, &count));
        char text[8] = {0};
        for (size_t k = 0; k < count && k < 7 && values[k] != 0; k++)
            text[k] = (char)values[k];
        fin_free(values);
        if (strcasecmp(text, "RAS") == 0)
            *space = 1;
        else if (strcasecmp(text, "LPS") == 0)
            *space = 0;
        else
            fin_warning("%s: field data SPACE '%s' is neither RAS nor LPS: taken as LPS", r->path,
                        text);
    }
    return FIN_OK;
}

/* Arrays of piece 0 that every piece has (same name and components), concatenated. */
static int merge_arrays(vtp_reader *r, vtp_piece *pieces, size_t n_pieces, int cells,
                        const size_t *tuples, fin_raw_array_list *out)
{
    fin_raw_array_list *first = cells ? &pieces[0].cell_arrays : &pieces[0].point_arrays;
    for (size_t i = 0; i < first->count; i++) {
        const fin_raw_array *a = first->items[i];
        size_t total = 0;
        int everywhere = 1;
        for (size_t p = 0; p < n_pieces && everywhere; p++) {
            fin_raw_array_list *list = cells ? &pieces[p].cell_arrays : &pieces[p].point_arrays;
            int found = 0;
            for (size_t j = 0; j < list->count; j++)
                if (strcmp(list->items[j]->name, a->name) == 0 &&
                    list->items[j]->components == a->components)
                    found = 1;
            everywhere = found;
            total += tuples[p];
        }
        if (!everywhere) {
            fin_warning("%s: array %s is not in every piece: dropped", r->path, a->name);
            continue;
        }
        fin_raw_array *merged;
        FIN_CALL(fin_raw_array_create(r->path, a->name, a->components, total, a->is_int, &merged));
        merged->is_vector = a->is_vector;
        size_t at = 0;
        for (size_t p = 0; p < n_pieces; p++) {
            fin_raw_array_list *list = cells ? &pieces[p].cell_arrays : &pieces[p].point_arrays;
            for (size_t j = 0; j < list->count; j++)
                if (strcmp(list->items[j]->name, a->name) == 0 &&
                    list->items[j]->components == a->components) {
                    size_t n = list->items[j]->tuples * (size_t)a->components;
                    memcpy(merged->values + at, list->items[j]->values, n * sizeof(double));
                    at += n;
                    break;
                }
        }
        FIN_CALL(fin_raw_array_list_append(out, &merged));
    }
    return FIN_OK;
}

static int add_cells(fin_surface_builder *b, const vtp_cells *cells, int64_t point_base,
                     size_t first_file_cell, int strips, int64_t **scratch, size_t *capacity)
{
    for (size_t c = 0; c < cells->n; c++) {
        size_t n = (size_t)(cells->offsets[c + 1] - cells->offsets[c]);
        if (n > *capacity) {
            int64_t *grown = fin_realloc_array(*scratch, n, sizeof *grown);
            if (!grown)
                return fin_error(FIN_ERR_MEMORY, "%s: out of memory", b->path);
            *scratch = grown;
            *capacity = n;
        }
        const int64_t *ids = cells->connectivity + cells->offsets[c];
        for (size_t k = 0; k < n; k++)
            (*scratch)[k] = ids[k] + point_base;
        if (strips)
            FIN_CALL(fin_surface_add_strip(b, *scratch, n, first_file_cell + c, "strip", (long)c));
        else
            FIN_CALL(fin_surface_add_polygon(b, *scratch, n, first_file_cell + c, "polygon",
                                             (long)c));
    }
    return FIN_OK;
}

static int build(vtp_reader *r, vtp_piece *pieces, size_t n_pieces, int space, fin_mesh **out)
{
    int status = FIN_OK;
    fin_mesh *mesh = NULL;
    double *points = NULL;
    size_t *point_tuples = NULL, *cell_tuples = NULL;
    int64_t *scratch = NULL;
    size_t scratch_capacity = 0;
    fin_raw_array_list point_arrays = {0, NULL}, cell_arrays = {0, NULL};
    fin_surface_builder b;
    fin_surface_builder_init(&b, r->path, NULL);
    size_t n_points = 0, n_file_cells = 0;
    point_tuples = fin_calloc(n_pieces, sizeof *point_tuples);
    cell_tuples = fin_calloc(n_pieces, sizeof *cell_tuples);
    if (!point_tuples || !cell_tuples) {
        status = fin_error(FIN_ERR_MEMORY, "%s: out of memory", r->path);
        goto cleanup;
    }
    for (size_t p = 0; p < n_pieces; p++) {
        point_tuples[p] = pieces[p].n_points;
        cell_tuples[p] = pieces[p].n_verts + pieces[p].n_lines + pieces[p].polys.n +
                         pieces[p].strips.n;
        n_points += point_tuples[p];
        n_file_cells += cell_tuples[p];
    }
    points = fin_malloc((n_points ? 3 * n_points : 1) * sizeof *points);
    if (!points) {
        status = fin_error(FIN_ERR_MEMORY, "%s: out of memory for %zu points", r->path, n_points);
        goto cleanup;
    }
    size_t at = 0;
    for (size_t p = 0; p < n_pieces; p++) {
        if (pieces[p].n_points)
            memcpy(points + 3 * at, pieces[p].points, 3 * pieces[p].n_points * sizeof *points);
        at += pieces[p].n_points;
    }
    FIN_TRY(fin_mesh_create(&mesh));
    FIN_TRY(fin_mesh_set_points(mesh, n_points, points));
    b.mesh = mesh;
    size_t point_base = 0, cell_base = 0;
    for (size_t p = 0; p < n_pieces; p++) {
        /* indices are local to the piece: check them against the piece's points */
        const vtp_cells *blocks[2] = {&pieces[p].polys, &pieces[p].strips};
        for (int k = 0; k < 2; k++)
            for (size_t i = 0; i < (size_t)(blocks[k]->n ? blocks[k]->offsets[blocks[k]->n] : 0); i++)
                if ((uint64_t)blocks[k]->connectivity[i] >= pieces[p].n_points) {
                    status = fin_error(FIN_ERR_INPUT,
                                       "%s: line %ld: <%s> connectivity value %zu: point index %lld "
                                       "out of range [0, %zu)",
                                       r->path, blocks[k]->line, k ? "Strips" : "Polys", i,
                                       (long long)blocks[k]->connectivity[i], pieces[p].n_points);
                    goto cleanup;
                }
        size_t base = cell_base + pieces[p].n_verts + pieces[p].n_lines;
        FIN_TRY(add_cells(&b, &pieces[p].polys, (int64_t)point_base, base, 0, &scratch,
                          &scratch_capacity));
        FIN_TRY(add_cells(&b, &pieces[p].strips, (int64_t)point_base, base + pieces[p].polys.n, 1,
                          &scratch, &scratch_capacity));
        point_base += pieces[p].n_points;
        cell_base += cell_tuples[p];
    }
    fin_surface_builder_report(&b);
    FIN_TRY(merge_arrays(r, pieces, n_pieces, 0, point_tuples, &point_arrays));
    FIN_TRY(merge_arrays(r, pieces, n_pieces, 1, cell_tuples, &cell_arrays));
    FIN_TRY(fin_surface_set_input_space(mesh, space == 1));
    if (space == 1) {
        fin_raw_arrays_to_lps(&point_arrays);
        fin_raw_arrays_to_lps(&cell_arrays);
    }
    FIN_TRY(fin_raw_arrays_attach(mesh, &point_arrays, 0, NULL, 0, r->path));
    FIN_TRY(fin_raw_arrays_attach(mesh, &cell_arrays, 1, b.parent, n_file_cells, r->path));
    FIN_TRY(fin_mesh_validate(mesh, r->path));
    *out = mesh;
    mesh = NULL;
cleanup:
    fin_surface_builder_free(&b);
    fin_raw_array_list_clear(&point_arrays);
    fin_raw_array_list_clear(&cell_arrays);
    fin_free(scratch);
    fin_free(points);
    fin_free(point_tuples);
    fin_free(cell_tuples);
    fin_mesh_destroy(&mesh);
    return status;
}

/**
 * Read a VTK XML PolyData file (every data mode, zlib, UInt32/UInt64 headers).
 * @param[in]  path  file name (named in every error, with the line and DataArray)
 * @param[out] out   new validated mesh in LPS (NULL on failure); metadata "input_space"
 * @return FIN_OK, FIN_ERR_IO, FIN_ERR_FORMAT, FIN_ERR_INPUT, FIN_ERR_MEMORY
 */
int fin_vtp_read(const char *path, fin_mesh **out)
{
    int status = FIN_OK;
    vtp_reader r;
    vtp_piece *pieces = NULL;
    size_t n_pieces = 0;
    char text[64];
    memset(&r, 0, sizeof r);
    *out = NULL;
    r.path = path;
    r.doc.path = path;
    FIN_TRY(fin_file_read_all(path, &r.doc.data, &r.doc.size));
    FIN_TRY(xml_parse(&r.doc));
    long root = -1;
    for (size_t i = 0; i < r.doc.n_nodes; i++)
        if (r.doc.nodes[i].parent < 0) {
            root = (long)i;
            break;
        }
    if (root < 0 || !name_is(r.doc.nodes[root].name, r.doc.nodes[root].name_length, "VTKFile")) {
        status = fin_error(FIN_ERR_FORMAT, "%s: not a VTK XML file (no <VTKFile> element)", path);
        goto cleanup;
    }
    long line = line_of(&r.doc, r.doc.nodes[root].start);
    attr_text(&r.doc, root, "type", text, sizeof text);
    if (strcmp(text, "PolyData") != 0) {
        status = fin_error(FIN_ERR_FORMAT, "%s: line %ld: VTKFile type '%s' is not PolyData", path,
                           line, text);
        goto cleanup;
    }
    attr_text(&r.doc, root, "byte_order", text, sizeof text);
    if (strcmp(text, "BigEndian") == 0)
        r.big_endian = 1;
    else if (text[0] && strcmp(text, "LittleEndian") != 0) {
        status = fin_error(FIN_ERR_FORMAT, "%s: line %ld: byte_order '%s'", path, line, text);
        goto cleanup;
    }
    r.header_size = 4;
    attr_text(&r.doc, root, "header_type", text, sizeof text);
    if (strcmp(text, "UInt64") == 0)
        r.header_size = 8;
    else if (text[0] && strcmp(text, "UInt32") != 0) {
        status = fin_error(FIN_ERR_FORMAT, "%s: line %ld: header_type '%s' (UInt32 or UInt64)",
                           path, line, text);
        goto cleanup;
    }
    if (attr_text(&r.doc, root, "compressor", text, sizeof text) && text[0]) {
        if (strcmp(text, "vtkZLibDataCompressor") != 0) {
            status = fin_error(FIN_ERR_FORMAT,
                               "%s: line %ld: compressor '%s' is not supported (only "
                               "vtkZLibDataCompressor)",
                               path, line, text);
            goto cleanup;
        }
        r.compressed = 1;
    }
    long poly = child(&r.doc, root, "PolyData");
    if (poly < 0) {
        status = fin_error(FIN_ERR_FORMAT, "%s: no <PolyData> element", path);
        goto cleanup;
    }
    int space;
    FIN_TRY(read_space(&r, child(&r.doc, poly, "FieldData"), &space));
    for (long c = r.doc.nodes[poly].first_child; c >= 0; c = r.doc.nodes[c].next_sibling)
        if (name_is(r.doc.nodes[c].name, r.doc.nodes[c].name_length, "Piece"))
            n_pieces++;
    if (!n_pieces) {
        status = fin_error(FIN_ERR_FORMAT, "%s: <PolyData> has no <Piece>", path);
        goto cleanup;
    }
    pieces = fin_calloc(n_pieces, sizeof *pieces);
    if (!pieces) {
        status = fin_error(FIN_ERR_MEMORY, "%s: out of memory", path);
        goto cleanup;
    }
    size_t k = 0;
    for (long c = r.doc.nodes[poly].first_child; c >= 0; c = r.doc.nodes[c].next_sibling)
        if (name_is(r.doc.nodes[c].name, r.doc.nodes[c].name_length, "Piece"))
            FIN_TRY(read_piece(&r, c, &pieces[k++]));
    FIN_TRY(build(&r, pieces, n_pieces, space, out));
cleanup:
    for (size_t i = 0; pieces && i < n_pieces; i++)
        piece_free(&pieces[i]);
    fin_free(pieces);
    fin_free(r.doc.nodes);
    fin_free(r.doc.attrs);
    fin_free(r.doc.data);
    return status;
}
