/* text.c: text for figure labels with FreeType and DejaVu Sans.
 *
 * A string is decoded from UTF-8, laid out with the face's advances and
 * kerning (light hinting, FT_LOAD_TARGET_LIGHT, which keeps glyph shapes and
 * only snaps vertically), rendered glyph by glyph as 8-bit antialiased
 * coverage into a temporary mask, and the mask is blended into the image
 * (coverage = alpha), either as is or rotated 90 degrees for vertical labels.
 * Everything is integer arithmetic after FreeType: deterministic.
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#include "text.h"

#include "log.h"

#include <ft2build.h>
#include FT_FREETYPE_H

#include <stdlib.h>
#include <string.h>

struct fin_font {
    FT_Library library;
    FT_Face face;
    int pixels; /* the size last set on the face */
};

int fin_font_open(const char *path, fin_font **out)
{
    *out = NULL;
    if (!path)
        path = getenv("FINESSE_FONT");
    if (!path || !*path)
        path = FIN_FONT_DEFAULT_PATH;
    fin_font *font = fin_calloc(1, sizeof *font);
    if (!font)
        return fin_error(FIN_ERR_MEMORY, "out of memory for a font");
    if (FT_Init_FreeType(&font->library)) {
        fin_free(font);
        return fin_error(FIN_ERR_INTERNAL, "FreeType could not be initialised");
    }
    if (FT_New_Face(font->library, path, 0, &font->face)) {
        FT_Done_FreeType(font->library);
        fin_free(font);
        return fin_error(FIN_ERR_IO,
                         "%s: cannot open the font (install the Debian package fonts-dejavu-core, "
                         "or set FINESSE_FONT to a TrueType file)", path);
    }
    *out = font;
    return FIN_OK;
}

void fin_font_close(fin_font **font)
{
    if (!font || !*font)
        return;
    FT_Done_Face((*font)->face);
    FT_Done_FreeType((*font)->library);
    fin_free(*font);
    *font = NULL;
}

/* Next code point of UTF-8 text (invalid bytes give U+FFFD); advances *p. */
static unsigned long utf8_next(const unsigned char **p)
{
    const unsigned char *s = *p;
    unsigned long c = s[0];
    int extra = 0;
    if (c < 0x80)
        extra = 0;
    else if ((c & 0xE0) == 0xC0)
        c &= 0x1F, extra = 1;
    else if ((c & 0xF0) == 0xE0)
        c &= 0x0F, extra = 2;
    else if ((c & 0xF8) == 0xF0)
        c &= 0x07, extra = 3;
    else {
        *p = s + 1;
        return 0xFFFD;
    }
    for (int i = 1; i <= extra; i++) {
        if ((s[i] & 0xC0) != 0x80) {
            *p = s + i;
            return 0xFFFD;
        }
        c = (c << 6) | (s[i] & 0x3F);
    }
    *p = s + 1 + extra;
    return c;
}

static int set_size(fin_font *font, int pixels)
{
    if (pixels < 1)
        pixels = 1;
    if (font->pixels != pixels) {
        if (FT_Set_Pixel_Sizes(font->face, 0, (FT_UInt)pixels))
            return fin_error(FIN_ERR_INTERNAL, "FreeType: cannot set a %d px size", pixels);
        font->pixels = pixels;
    }
    return FIN_OK;
}

/* Lay out (and with @p mask, render) the text; the mask is width x (ascent+descent). */
static int layout(fin_font *font, const char *text, fin_text_extent *extent, unsigned char *mask,
                  int mask_width, int mask_height)
{
    FT_Face face = font->face;
    int ascent = (int)((face->size->metrics.ascender + 63) >> 6);
    int descent = (int)((-face->size->metrics.descender + 63) >> 6);
    long pen = 0; /* 26.6 */
    int right = 0;
    FT_UInt previous = 0;
    const unsigned char *p = (const unsigned char *)text;
    while (*p) {
        unsigned long code = utf8_next(&p);
        FT_UInt glyph = FT_Get_Char_Index(face, code);
        if (previous && glyph && FT_HAS_KERNING(face)) {
            FT_Vector kern;
            if (!FT_Get_Kerning(face, previous, glyph, FT_KERNING_DEFAULT, &kern))
                pen += kern.x;
        }
        if (FT_Load_Glyph(face, glyph, FT_LOAD_TARGET_LIGHT | (mask ? FT_LOAD_RENDER : 0)))
            return fin_error(FIN_ERR_INTERNAL, "FreeType: cannot load glyph U+%04lX", code);
        FT_GlyphSlot slot = face->glyph;
        int origin = (int)((pen + 32) >> 6);
        if (mask) {
            const FT_Bitmap *bitmap = &slot->bitmap;
            for (unsigned row = 0; row < bitmap->rows; row++) {
                int y = ascent - slot->bitmap_top + (int)row;
                if (y < 0 || y >= mask_height)
                    continue;
                for (unsigned col = 0; col < bitmap->width; col++) {
                    int x = origin + slot->bitmap_left + (int)col;
                    if (x < 0 || x >= mask_width)
                        continue;
                    unsigned char v = bitmap->buffer[(long)row * bitmap->pitch + (long)col];
                    unsigned char *m = mask + (size_t)y * (size_t)mask_width + (size_t)x;
                    unsigned sum = *m + v;
                    *m = (unsigned char)(sum > 255 ? 255 : sum);
                }
            }
        }
        int glyph_right = origin + (int)((slot->metrics.horiBearingX + slot->metrics.width + 63) >> 6);
        pen += slot->advance.x;
        int advance_right = (int)((pen + 63) >> 6);
        int r = glyph_right > advance_right ? glyph_right : advance_right;
        if (r > right)
            right = r;
        previous = glyph;
    }
    extent->width = right;
    extent->ascent = ascent;
    extent->descent = descent;
    return FIN_OK;
}

int fin_text_measure(fin_font *font, int pixels, const char *text, fin_text_extent *extent)
{
    FIN_CALL(set_size(font, pixels));
    return layout(font, text, extent, NULL, 0, 0);
}

int fin_text_draw(fin_image *image, fin_font *font, int pixels, const char *text, int x, int y,
                  const unsigned char rgb[3], enum fin_text_direction direction)
{
    fin_text_extent extent;
    FIN_CALL(fin_text_measure(font, pixels, text, &extent));
    int w = extent.width, h = extent.ascent + extent.descent;
    if (w <= 0 || h <= 0)
        return FIN_OK;
    unsigned char *mask = fin_calloc((size_t)w * (size_t)h, 1);
    if (!mask)
        return fin_error(FIN_ERR_MEMORY, "out of memory for text");
    int status = layout(font, text, &extent, mask, w, h);
    if (status == FIN_OK) {
        for (int j = 0; j < h; j++)
            for (int i = 0; i < w; i++) {
                int alpha = mask[(size_t)j * (size_t)w + (size_t)i];
                if (!alpha)
                    continue;
                if (direction == FIN_TEXT_UP) /* (i, j) -> (j, w-1-i): 90 degrees counter-clockwise */
                    fin_image_blend(image, x + j, y + (w - 1 - i), rgb, alpha);
                else
                    fin_image_blend(image, x + i, y + j, rgb, alpha);
            }
    }
    fin_free(mask);
    return status;
}
