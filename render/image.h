/* image.h: an 8-bit RGB raster (rows top to bottom) and the 2D drawing figures need.
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#ifndef FIN_IMAGE_H
#define FIN_IMAGE_H

#include <stddef.h>

typedef struct fin_image {
    int width, height;  /**< pixels */
    unsigned char *rgb; /**< 3*width*height bytes, row 0 at the top */
} fin_image;

/**
 * Ask the kernel to back the 2 MiB-aligned interior of a fresh allocation with
 * transparent huge pages (madvise MADV_HUGEPAGE; a no-op where THP is off or the
 * block is small).  For the large buffers of a figure that are written once per
 * frame: the first touch of a 4 KiB page costs a page fault (~10 us in a VM),
 * so a 16 MB buffer costs ~40 ms of first-frame time without this.
 */
void fin_image_advise_huge_pages(void *block, size_t size);
/** A new image filled with @p background (NULL: white). */
int fin_image_create(int width, int height, const unsigned char background[3], fin_image **out);
/** Free an image; accepts NULL and *image == NULL; sets *image = NULL. */
void fin_image_destroy(fin_image **image);
/** Fill a rectangle (clipped to the image). */
void fin_image_fill_rect(fin_image *image, int x, int y, int width, int height,
                         const unsigned char rgb[3]);
/** Blend @p rgb over pixel (x, y) with coverage @p alpha in 0..255 (clipped). */
void fin_image_blend(fin_image *image, int x, int y, const unsigned char rgb[3], int alpha);
/**
 * Box-filter downsampling of a bottom-up RGBA buffer (@p factor x @p factor
 * source pixels per output pixel) into the rectangle of @p image with its
 * top-left corner at (x, y); the source is factor*width x factor*height pixels
 * at the bottom-left of a buffer with rows of @p source_width pixels.
 */
void fin_image_downsample_rgba(fin_image *image, int x, int y, int width, int height,
                               const unsigned char *rgba, int source_width, int factor);
/**
 * Root-mean-square difference of two images of equal size over all channels
 * (0..255 scale).  @p diff (may be NULL) receives an image of the absolute
 * differences amplified 4x for viewing.
 */
int fin_image_rmse(const fin_image *a, const fin_image *b, double *rmse, fin_image **diff);

#endif /* FIN_IMAGE_H */
