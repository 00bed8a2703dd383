/* gl_scene.h: drawing a prepared figure scene with OpenGL 1.x (fixed function).
 *
 * Only GL calls, no context code (gl_context.h provides the context), so the
 * same drawing works with OSMesa or EGL.  Geometry arrives as flat float
 * arrays prepared by figure.c: triangles with per-vertex normals and, for a
 * coloured field, a 1D texture coordinate into the colormap (so values are
 * interpolated before colour mapping); indexed where the vertices are shared
 * (point fields, plain surfaces: 6x fewer vertices to transform and upload),
 * 3 vertices per triangle where they are not (cell fields).
 *
 * Lighting: one directional headlight along the view direction, no specular:
 *     colour = base * (FIN_GL_AMBIENT + FIN_GL_DIFFUSE * |n . v|)
 * (two-sided: the back face uses the flipped normal), so a surface facing the
 * viewer shows the exact colormap colour and one seen edge-on FIN_GL_AMBIENT of it.
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#ifndef FIN_GL_SCENE_H
#define FIN_GL_SCENE_H

#include <stddef.h>

#define FIN_GL_AMBIENT 0.4
#define FIN_GL_DIFFUSE 0.6

/** Triangles: indexed (3 indices each into shared vertices) or, without indices, 3 vertices each. */
typedef struct fin_gl_surface {
    size_t n_vertices;  /**< vertices in the arrays (3 per triangle when unindexed) */
    float *xyz;         /**< 3*n_vertices, mm */
    float *normal;      /**< 3*n_vertices, unit */
    float *texcoord;    /**< n_vertices colormap coordinates, NULL: plain colour */
    unsigned *index;    /**< n_indices vertex numbers, 3 per triangle; NULL: unindexed */
    size_t n_indices;
    float rgba[4];      /**< colour (alpha < 1: semi-transparent overlay) when untextured */
} fin_gl_surface;

/** Line segments of one colour. */
typedef struct fin_gl_lines {
    size_t n_segments;
    float *xyz;         /**< 6*n_segments, mm */
    float rgb[3];
    float alpha;        /**< opacity (0 or 1: opaque; below 1 blended over the surface) */
    float width;        /**< final-image pixels */
} fin_gl_lines;

typedef struct fin_gl_scene {
    const fin_gl_surface *surface;     /**< the opaque surface */
    const fin_gl_surface *nan_surface; /**< triangles without a finite value (plain, may be NULL) */
    const unsigned char (*colormap)[3]; /**< 256 entries when surface->texcoord */
    const fin_gl_lines *edges;         /**< element edges or NULL */
    const fin_gl_lines *outlines;      /**< region outlines (n_outlines) or NULL */
    size_t n_outlines;
    const fin_gl_surface *overlay;     /**< semi-transparent target or NULL */
} fin_gl_scene;

/** An orthographic camera. */
typedef struct fin_gl_camera {
    double center[3];  /**< the point at the middle of the viewport, mm */
    double right[3], up[3], toward[3]; /**< orthonormal; toward points from the scene to the viewer */
    double half_width, half_height;    /**< half extents of the view, mm */
    double distance;   /**< eye = center + distance*toward, mm */
    double depth_near, depth_far;      /**< clip distances from the eye, mm */
} fin_gl_camera;

/** Clear the whole @p width x @p height buffer to @p background (RGB 0..1). */
void fin_gl_scene_clear(int width, int height, const float background[3]);
/**
 * Draw @p scene through @p camera into the viewport (x, y, width, height) of
 * the buffer (GL coordinates, origin bottom-left); @p supersample scales line
 * widths.  Returns FIN_OK or the GL error as FIN_ERR_INTERNAL.
 */
int fin_gl_scene_draw(const fin_gl_scene *scene, const fin_gl_camera *camera, int x, int y,
                      int width, int height, int supersample);

#endif /* FIN_GL_SCENE_H */
