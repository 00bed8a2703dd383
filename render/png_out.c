/* png_out.c: 8-bit RGB PNG output through libpng into an atomic file, and a
 * reader used by the image tests (baselines).
 *
 * Determinism: no tIME chunk, fixed compression settings, text chunks in the
 * order given; the same pixels and text give the same bytes.  Compression:
 * the "up" filter and zlib's run-length strategy: figures are mostly flat
 * areas, and this is ~5x faster than the adaptive filters (0.02 s against
 * 0.14 s CPU for 1920x1080) for files ~20 % larger.
 *
 * libpng reports errors by longjmp: each function keeps the state it must
 * free in variables that are volatile across setjmp and frees it at one exit.
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#include "png_out.h"

#include "fileio.h"
#include "log.h"

#include <errno.h>
#include <png.h>
#include <setjmp.h>
#include <string.h>
#include <zlib.h>

static void png_error_handler(png_structp png, png_const_charp message)
{
    const char *path = png_get_error_ptr(png);
    fin_error(FIN_ERR_IO, "%s: PNG: %s", path ? path : "(png)", message);
    png_longjmp(png, 1);
}

static void png_warning_handler(png_structp png, png_const_charp message)
{
    (void)png;
    (void)message;
}

int fin_png_write(const fin_image *image, const char *path, const char *const *text)
{
    fin_atomic_file file = {0};
    FIN_CALL(fin_png_write_uncommitted(image, path, text, &file));
    return fin_atomic_commit(&file);
}

int fin_png_write_uncommitted(const fin_image *image, const char *path, const char *const *text,
                              fin_atomic_file *out)
{
    fin_atomic_file file = {0};
    png_structp png = NULL;
    png_infop info = NULL;
    png_textp volatile chunks = NULL;
    int status = FIN_OK;
    memset(out, 0, sizeof *out);

    FIN_TRY(fin_atomic_open(path, &file));
    png = png_create_write_struct(PNG_LIBPNG_VER_STRING, (png_voidp)path, png_error_handler,
                                  png_warning_handler);
    if (png)
        info = png_create_info_struct(png);
    if (!png || !info) {
        status = fin_error(FIN_ERR_MEMORY, "%s: out of memory for the PNG writer", path);
        goto cleanup;
    }
    size_t volatile n_text = 0;
    while (text && text[2 * n_text])
        n_text++;
    if (n_text) {
        chunks = fin_calloc(n_text, sizeof *chunks);
        if (!chunks) {
            status = fin_error(FIN_ERR_MEMORY, "%s: out of memory for PNG text", path);
            goto cleanup;
        }
        for (size_t i = 0; i < n_text; i++) {
            const char *value = text[2 * i + 1];
            size_t length = strlen(value);
            int utf8 = 0; /* tEXt/zTXt are Latin-1: UTF-8 beyond ASCII goes into iTXt */
            for (const char *c = value; *c; c++)
                utf8 |= (unsigned char)*c >= 0x80;
            if (utf8)
                chunks[i].compression = length > 200 ? PNG_ITXT_COMPRESSION_zTXt : PNG_ITXT_COMPRESSION_NONE;
            else
                chunks[i].compression = length > 200 ? PNG_TEXT_COMPRESSION_zTXt : PNG_TEXT_COMPRESSION_NONE;
            chunks[i].key = (png_charp)text[2 * i];
            chunks[i].text = (png_charp)value;
            if (utf8)
                chunks[i].itxt_length = length;
            else
                chunks[i].text_length = length;
        }
    }
    if (setjmp(png_jmpbuf(png))) {
        status = FIN_ERR_IO;
        goto cleanup;
    }
    png_init_io(png, file.stream);
    /* "up" filter + run-length zlib: 5x faster than adaptive filters at level 6 for
     * figures (mostly flat areas), files ~20 % larger */
    png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_UP);
    png_set_compression_level(png, 6);
    png_set_compression_strategy(png, Z_RLE);
    png_set_IHDR(png, info, (png_uint_32)image->width, (png_uint_32)image->height, 8,
                 PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
                 PNG_FILTER_TYPE_DEFAULT);
    if (n_text)
        png_set_text(png, info, chunks, (int)n_text);
    png_write_info(png, info);
    for (int row = 0; row < image->height; row++)
        png_write_row(png, image->rgb + 3 * (size_t)row * (size_t)image->width);
    png_write_end(png, info);
    png_destroy_write_struct(&png, &info);
    png = NULL;
    info = NULL;
    /* close now (a full disk shows here, before any figure is renamed into place) */
    int closed = fflush(file.stream) == 0 && !ferror(file.stream);
    closed &= fclose(file.stream) == 0;
    file.stream = NULL;
    if (!closed) {
        status = fin_error(FIN_ERR_IO, "%s: write failed: %s", path, strerror(errno));
        goto cleanup;
    }
    *out = file;
cleanup:
    if (png)
        png_destroy_write_struct(&png, info ? &info : NULL);
    fin_free(chunks);
    if (status != FIN_OK)
        fin_atomic_abort(&file);
    return status;
}

int fin_png_read(const char *path, fin_image **out)
{
    FILE *volatile stream = NULL;
    png_structp png = NULL;
    png_infop info = NULL;
    fin_image *volatile image = NULL;
    int status = FIN_OK;
    *out = NULL;

    stream = fopen(path, "rb");
    if (!stream)
        return fin_error(FIN_ERR_IO, "%s: cannot open for reading", path);
    png = png_create_read_struct(PNG_LIBPNG_VER_STRING, (png_voidp)path, png_error_handler,
                                 png_warning_handler);
    if (png)
        info = png_create_info_struct(png);
    if (!png || !info) {
        status = fin_error(FIN_ERR_MEMORY, "%s: out of memory for the PNG reader", path);
        goto cleanup;
    }
    if (setjmp(png_jmpbuf(png))) {
        status = FIN_ERR_FORMAT;
        goto cleanup;
    }
    png_init_io(png, stream);
    png_read_info(png, info);
    png_uint_32 width = png_get_image_width(png, info), height = png_get_image_height(png, info);
    int color = png_get_color_type(png, info);
    if (png_get_bit_depth(png, info) != 8 ||
        (color != PNG_COLOR_TYPE_RGB && color != PNG_COLOR_TYPE_RGB_ALPHA)) {
        status = fin_error(FIN_ERR_FORMAT, "%s: only 8-bit RGB/RGBA PNG files are read", path);
        goto cleanup;
    }
    if (color == PNG_COLOR_TYPE_RGB_ALPHA)
        png_set_strip_alpha(png);
    png_read_update_info(png, info);
    fin_image *created = NULL;
    FIN_TRY(fin_image_create((int)width, (int)height, NULL, &created));
    image = created;
    for (png_uint_32 row = 0; row < height; row++)
        png_read_row(png, image->rgb + 3 * (size_t)row * width, NULL);
    png_read_end(png, NULL);
    *out = image;
    image = NULL;
cleanup:
    if (png)
        png_destroy_read_struct(&png, info ? &info : NULL, NULL);
    if (stream)
        fclose(stream);
    fin_image *left = image;
    fin_image_destroy(&left);
    return status;
}
