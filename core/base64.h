/* base64.h: base64 decoding (RFC 4648) as a stream, and encoding.
 *
 * The decoder reads 4-character groups and skips whitespace.  A group may
 * end in padding ("xx==", "xxx=") and decoding goes on after it: VTK's XML
 * writers encode a binary header and the data after it as two separate
 * base64 runs, each padded, so reading the concatenation group by group
 * gives exactly the header bytes followed by the data bytes.  A final
 * unpadded group of 2 or 3 characters is accepted.
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#ifndef FIN_BASE64_H
#define FIN_BASE64_H

#include <stddef.h>

typedef struct fin_base64_stream {
    const char *text;
    size_t length;
    size_t pos;                 /**< next character to read */
    unsigned char pending[3];   /**< decoded bytes not handed out yet */
    int pending_count;
    int pending_used;
} fin_base64_stream;

/** Start decoding @p length characters at @p text. */
void fin_base64_stream_init(fin_base64_stream *stream, const char *text, size_t length);
/**
 * Decode up to @p n bytes into @p out; *got receives how many (less than n
 * only at the end of the text).  Returns 0, or -1 at a character that is not
 * base64 (stream->pos then indexes it).
 */
int fin_base64_read(fin_base64_stream *stream, unsigned char *out, size_t n, size_t *got);
/** Most bytes the rest of the stream can still give. */
size_t fin_base64_bytes_left(const fin_base64_stream *stream);
/** Encode @p n bytes into @p out (4*ceil(n/3) characters and a NUL); returns the length. */
size_t fin_base64_encode(const unsigned char *in, size_t n, char *out);

#endif /* FIN_BASE64_H */
