/* image.c: RGB rasters, rectangle fills, alpha blending, box-filter
 * downsampling of the supersampled GL buffer, and image RMSE for tests.
 *
 * Antialiasing of the 3D panels is supersampling: GL draws at factor x the
 * final size and fin_image_downsample_rgba averages each factor x factor
 * block (a box filter; exact integer arithmetic, so deterministic).
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#include "image.h"

#include "log.h"

#include <math.h>
#include <stdint.h>
#include <string.h>
#include <sys/mman.h>

void fin_image_advise_huge_pages(void *block, size_t size)
{
#ifdef MADV_HUGEPAGE
    const uintptr_t huge = (uintptr_t)2 << 20;
    uintptr_t begin = ((uintptr_t)block + huge - 1) & ~(huge - 1);
    uintptr_t end = ((uintptr_t)block + size) & ~(huge - 1);
    if (block && end > begin)
        (void)madvise((void *)begin, end - begin, MADV_HUGEPAGE); /* advice only: failure is harmless */
#else
    (void)block;
    (void)size;
#endif
}

int fin_image_create(int width, int height, const unsigned char background[3], fin_image **out)
{
    static const unsigned char white[3] = {255, 255, 255};
    *out = NULL;
    if (width <= 0 || height <= 0)
        return fin_error(FIN_ERR_INPUT, "image size %dx%d: both must be positive", width, height);
    fin_image *image = fin_calloc(1, sizeof *image);
    if (!image)
        return fin_error(FIN_ERR_MEMORY, "out of memory for an image");
    image->rgb = fin_malloc((size_t)width * (size_t)height * 3);
    if (!image->rgb) {
        fin_free(image);
        return fin_error(FIN_ERR_MEMORY, "out of memory for a %dx%d image", width, height);
    }
    fin_image_advise_huge_pages(image->rgb, (size_t)width * (size_t)height * 3);
    image->width = width;
    image->height = height;
    const unsigned char *bg = background ? background : white;
    size_t n = (size_t)width * (size_t)height;
    for (size_t i = 0; i < n; i++)
        memcpy(image->rgb + 3 * i, bg, 3);
    *out = image;
    return FIN_OK;
}

void fin_image_destroy(fin_image **image)
{
    if (!image || !*image)
        return;
    fin_free((*image)->rgb);
    fin_free(*image);
    *image = NULL;
}

void fin_image_fill_rect(fin_image *image, int x, int y, int width, int height,
                         const unsigned char rgb[3])
{
    int x0 = x < 0 ? 0 : x, y0 = y < 0 ? 0 : y;
    int x1 = x + width > image->width ? image->width : x + width;
    int y1 = y + height > image->height ? image->height : y + height;
    for (int j = y0; j < y1; j++)
        for (int i = x0; i < x1; i++)
            memcpy(image->rgb + 3 * ((size_t)j * (size_t)image->width + (size_t)i), rgb, 3);
}

void fin_image_blend(fin_image *image, int x, int y, const unsigned char rgb[3], int alpha)
{
    if (x < 0 || y < 0 || x >= image->width || y >= image->height || alpha <= 0)
        return;
    if (alpha > 255)
        alpha = 255;
    unsigned char *p = image->rgb + 3 * ((size_t)y * (size_t)image->width + (size_t)x);
    for (int c = 0; c < 3; c++)
        p[c] = (unsigned char)((p[c] * (255 - alpha) + rgb[c] * alpha + 127) / 255);
}

void fin_image_downsample_rgba(fin_image *image, int x, int y, int width, int height,
                               const unsigned char *rgba, int source_width, int factor)
{
    int n = factor * factor;
    int source_height = height * factor;
    if (factor == 2 && x >= 0 && y >= 0 && x + width <= image->width && y + height <= image->height) {
        /* the default: the same sums as below, in a loop the compiler can keep in registers */
        for (int j = 0; j < height; j++) {
            const unsigned char *s0 = rgba + 4 * (size_t)(source_height - 1 - 2 * j) * (size_t)source_width;
            const unsigned char *s1 = s0 - 4 * (size_t)source_width;
            unsigned char *p = image->rgb + 3 * ((size_t)(y + j) * (size_t)image->width + (size_t)x);
            for (int i = 0; i < width; i++, s0 += 8, s1 += 8, p += 3)
                for (int c = 0; c < 3; c++)
                    p[c] = (unsigned char)((unsigned)(s0[c] + s0[4 + c] + s1[c] + s1[4 + c] + 2) / 4);
        }
        return;
    }
    for (int j = 0; j < height; j++) {
        int ty = y + j;
        if (ty < 0 || ty >= image->height)
            continue;
        for (int i = 0; i < width; i++) {
            int tx = x + i;
            if (tx < 0 || tx >= image->width)
                continue;
            unsigned sum[3] = {0, 0, 0};
            for (int b = 0; b < factor; b++) {
                /* output row j (from the top) = source rows from the top j*factor + b,
                 * which the bottom-up buffer holds at source_height - 1 - (j*factor + b) */
                size_t row = (size_t)(source_height - 1 - (j * factor + b));
                const unsigned char *s = rgba + 4 * (row * (size_t)source_width + (size_t)(i * factor));
                for (int a = 0; a < factor; a++, s += 4) {
                    sum[0] += s[0];
                    sum[1] += s[1];
                    sum[2] += s[2];
                }
            }
            unsigned char *p = image->rgb + 3 * ((size_t)ty * (size_t)image->width + (size_t)tx);
            for (int c = 0; c < 3; c++)
                p[c] = (unsigned char)((sum[c] + (unsigned)n / 2) / (unsigned)n);
        }
    }
}

int fin_image_rmse(const fin_image *a, const fin_image *b, double *rmse, fin_image **diff)
{
    if (diff)
        *diff = NULL;
    if (a->width != b->width || a->height != b->height)
        return fin_error(FIN_ERR_INPUT, "images differ in size: %dx%d and %dx%d", a->width,
                         a->height, b->width, b->height);
    fin_image *d = NULL;
    if (diff)
        FIN_CALL(fin_image_create(a->width, a->height, NULL, &d));
    size_t n = 3 * (size_t)a->width * (size_t)a->height;
    double sum = 0.0;
    for (size_t i = 0; i < n; i++) {
        int delta = (int)a->rgb[i] - (int)b->rgb[i];
        sum += (double)(delta * delta);
        if (d) {
            int v = 4 * (delta < 0 ? -delta : delta);
            d->rgb[i] = (unsigned char)(255 - (v > 255 ? 255 : v));
        }
    }
    *rmse = sqrt(sum / (double)n);
    if (diff)
        *diff = d;
    return FIN_OK;
}
