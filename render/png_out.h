/* png_out.h: RGB PNG files (libpng), written atomically; reading for tests.
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#ifndef FIN_PNG_OUT_H
#define FIN_PNG_OUT_H

#include "fileio.h"
#include "image.h"

/**
 * Write @p image as an 8-bit RGB PNG to @p path atomically (temporary file,
 * then rename).  @p text holds key, value pairs ending with NULL (may be
 * NULL): short values go into tEXt chunks, values over 200 bytes into
 * compressed zTXt, values with UTF-8 beyond ASCII into iTXt.  No time
 * chunk is written, so the same image and text give the same bytes.
 */
int fin_png_write(const fin_image *image, const char *path, const char *const *text);
/**
 * As fin_png_write, but leave the file under its temporary name in @p file:
 * fin_atomic_commit(file) renames it onto @p path, fin_atomic_abort(file)
 * removes it (a stage writing several figures commits them all at the end).
 */
int fin_png_write_uncommitted(const fin_image *image, const char *path, const char *const *text,
                              fin_atomic_file *file);
/** Read an 8-bit RGB or RGBA PNG (alpha dropped) into a new image. */
int fin_png_read(const char *path, fin_image **out);

#endif /* FIN_PNG_OUT_H */
