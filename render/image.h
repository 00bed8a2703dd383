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
 * top-left corner at (x, y); the source is factor*width x factor*height.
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
