/* gl_context.h: an off-screen OpenGL context with an RGBA colour buffer and a depth buffer.
 *
 * The drawing code (gl_scene.c) uses only GL calls and this interface, so
 * that another implementation (EGL surfaceless with a pbuffer or FBO; works
 * on Debian 12 too) can replace OSMesa (context_osmesa.c), which upstream
 * Mesa is retiring.
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#ifndef FIN_GL_CONTEXT_H
#define FIN_GL_CONTEXT_H

typedef struct fin_gl_context fin_gl_context;

/** Create a context and make it current, with a @p width x @p height RGBA + 24-bit depth buffer. */
int fin_gl_context_create(int width, int height, fin_gl_context **out);
/** Resize the buffer (contents undefined) and keep the context current; keeps compiled shaders. */
int fin_gl_context_resize(fin_gl_context *context, int width, int height);
/** Finish drawing and return the RGBA pixels, bottom row first (owned by the context). */
const unsigned char *fin_gl_context_pixels(fin_gl_context *context);
/** Largest buffer the implementation allows. */
void fin_gl_context_max_size(const fin_gl_context *context, int *width, int *height);
/** Destroy; accepts NULL and *context == NULL; sets *context = NULL. */
void fin_gl_context_destroy(fin_gl_context **context);

#endif /* FIN_GL_CONTEXT_H */
