/* base64.c: base64 decoding stream and encoder (see base64.h; RFC 4648).
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#include "base64.h"

#include <string.h>

static const char alphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

static int sextet(char c)
{
    if (c >= 'A' && c <= 'Z')
        return c - 'A';
    if (c >= 'a' && c <= 'z')
        return c - 'a' + 26;
    if (c >= '0' && c <= '9')
        return c - '0' + 52;
    if (c == '+')
        return 62;
    if (c == '/')
        return 63;
    return -1;
}

static int is_blank(char c)
{
    return c == ' ' || c == '\n' || c == '\r' || c == '\t' || c == '\f' || c == '\v';
}

void fin_base64_stream_init(fin_base64_stream *stream, const char *text, size_t length)
{
    memset(stream, 0, sizeof *stream);
    stream->text = text;
    stream->length = length;
}

/* Decode the next group into pending; 0 at the end, 1 done, -1 bad character. */
static int next_group(fin_base64_stream *s)
{
    int values[4], count = 0, padding = 0;
    size_t bad = 0;
    while (count < 4 && s->pos < s->length) {
        char c = s->text[s->pos];
        if (is_blank(c)) {
            s->pos++;
            continue;
        }
        if (c == '=') {
            if (count < 2)
                return -1;
            padding++;
            values[count++] = 0;
            s->pos++;
            continue;
        }
        int v = sextet(c);
        if (v < 0 || padding) {
            bad = s->pos;
            s->pos = bad;
            return -1;
        }
        values[count++] = v;
        s->pos++;
    }
    if (count == 0)
        return 0;
    if (count == 1)
        return -1;
    if (count < 4) { /* unpadded end */
        padding = 4 - count;
        for (int k = count; k < 4; k++)
            values[k] = 0;
    }
    unsigned long bits = (unsigned long)values[0] << 18 | (unsigned long)values[1] << 12 |
                         (unsigned long)values[2] << 6 | (unsigned long)values[3];
    s->pending[0] = (unsigned char)(bits >> 16);
    s->pending[1] = (unsigned char)(bits >> 8);
    s->pending[2] = (unsigned char)bits;
    s->pending_count = 3 - padding;
    s->pending_used = 0;
    return 1;
}

int fin_base64_read(fin_base64_stream *stream, unsigned char *out, size_t n, size_t *got)
{
    size_t done = 0;
    while (done < n) {
        if (stream->pending_used < stream->pending_count) {
            out[done++] = stream->pending[stream->pending_used++];
            continue;
        }
        int status = next_group(stream);
        if (status < 0) {
            *got = done;
            return -1;
        }
        if (status == 0)
            break;
    }
    *got = done;
    return 0;
}

size_t fin_base64_bytes_left(const fin_base64_stream *stream)
{
    return (stream->length - stream->pos) / 4 * 3 + 3 +
           (size_t)(stream->pending_count - stream->pending_used);
}

size_t fin_base64_encode(const unsigned char *in, size_t n, char *out)
{
    size_t o = 0;
    for (size_t i = 0; i < n; i += 3) {
        unsigned long bits = (unsigned long)in[i] << 16;
        if (i + 1 < n)
            bits |= (unsigned long)in[i + 1] << 8;
        if (i + 2 < n)
            bits |= in[i + 2];
        out[o++] = alphabet[(bits >> 18) & 63];
        out[o++] = alphabet[(bits >> 12) & 63];
        out[o++] = i + 1 < n ? alphabet[(bits >> 6) & 63] : '=';
        out[o++] = i + 2 < n ? alphabet[bits & 63] : '=';
    }
    out[o] = '\0';
    return o;
}
