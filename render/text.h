/* text.h: antialiased text (FreeType, DejaVu Sans) blended into RGB images.
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#ifndef FIN_TEXT_H
#define FIN_TEXT_H

#include "image.h"

/** The default face (Debian package fonts-dejavu-core). */
#define FIN_FONT_DEFAULT_PATH "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf"

typedef struct fin_font fin_font;

/** Open a TrueType face; @p path NULL opens FIN_FONT_DEFAULT_PATH (env FINESSE_FONT overrides). */
int fin_font_open(const char *path, fin_font **out);
/** Close a face; accepts NULL and *font == NULL; sets *font = NULL. */
void fin_font_close(fin_font **font);

/** Size of UTF-8 @p text at @p pixels (em size): advance width and ascent/descent above/below the baseline. */
typedef struct fin_text_extent {
    int width;   /**< pixels from the pen start to the end of the last glyph */
    int ascent;  /**< pixels above the baseline (font-wide, not text-specific) */
    int descent; /**< pixels below the baseline (positive) */
} fin_text_extent;
int fin_text_measure(fin_font *font, int pixels, const char *text, fin_text_extent *extent);

/** Text direction for fin_text_draw. */
enum fin_text_direction {
    FIN_TEXT_HORIZONTAL = 0, /**< left to right */
    FIN_TEXT_UP = 1          /**< rotated 90 degrees counter-clockwise: reads bottom to top */
};

/**
 * Draw UTF-8 @p text in colour @p rgb with its bounding box (width x
 * ascent+descent, or the rotated box) at top-left (x, y); clipped to the image.
 */
int fin_text_draw(fin_image *image, fin_font *font, int pixels, const char *text, int x, int y,
                  const unsigned char rgb[3], enum fin_text_direction direction);

#endif /* FIN_TEXT_H */
