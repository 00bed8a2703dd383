/* context_osmesa.c: the off-screen GL context with Mesa's OSMesa (llvmpipe).
 *
 * Facts on Debian 12 (Mesa 22.3): link -lOSMesa only (with -lGL before it
 * every GL string is NULL and nothing renders); OSMesaCreateContextExt(
 * OSMESA_RGBA, 24, 0, 0, NULL) gives a depth buffer; the colour buffer is our
 * own memory, bottom row first (OSMesa's default Y_UP); no multisampling.
 * The Gallium driver is chosen by the environment (GALLIUM_DRIVER): tests pin
 * llvmpipe, the stage sets it when unset (softpipe rasterizes lines and
 * silhouettes differently: up to ~12 % of the pixels of a figure with edges).
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#include "gl_context.h"

#include "image.h"
#include "log.h"

#include <GL/osmesa.h>

struct fin_gl_context {
    OSMesaContext context;
    unsigned char *buffer; /* 4*width*height */
    int width, height;
    int max_width, max_height;
};

static int bind_buffer(fin_gl_context *c, int width, int height)
{
    if (width <= 0 || height <= 0)
        return fin_error(FIN_ERR_INPUT, "GL buffer %dx%d: both must be positive", width, height);
    if ((c->max_width > 0 && width > c->max_width) || (c->max_height > 0 && height > c->max_height))
        return fin_error(FIN_ERR_INPUT, "GL buffer %dx%d exceeds the OSMesa limit %dx%d", width,
                         height, c->max_width, c->max_height);
    unsigned char *buffer = fin_malloc((size_t)width * (size_t)height * 4);
    if (!buffer)
        return fin_error(FIN_ERR_MEMORY, "out of memory for a %dx%d GL buffer", width, height);
    fin_image_advise_huge_pages(buffer, (size_t)width * (size_t)height * 4);
    if (!OSMesaMakeCurrent(c->context, buffer, GL_UNSIGNED_BYTE, width, height)) {
        fin_free(buffer);
        return fin_error(FIN_ERR_INTERNAL, "OSMesaMakeCurrent failed for %dx%d", width, height);
    }
    fin_free(c->buffer);
    c->buffer = buffer;
    c->width = width;
    c->height = height;
    return FIN_OK;
}

int fin_gl_context_create(int width, int height, fin_gl_context **out)
{
    *out = NULL;
    fin_gl_context *c = fin_calloc(1, sizeof *c);
    if (!c)
        return fin_error(FIN_ERR_MEMORY, "out of memory for a GL context");
    c->context = OSMesaCreateContextExt(OSMESA_RGBA, 24, 0, 0, NULL);
    if (!c->context) {
        fin_free(c);
        return fin_error(FIN_ERR_INTERNAL, "OSMesaCreateContextExt failed (is libosmesa6 installed?)");
    }
    int status = bind_buffer(c, width, height);
    if (status != FIN_OK) {
        fin_gl_context_destroy(&c);
        return status;
    }
    GLint value = 0;
    OSMesaGetIntegerv(OSMESA_MAX_WIDTH, &value);
    c->max_width = value;
    OSMesaGetIntegerv(OSMESA_MAX_HEIGHT, &value);
    c->max_height = value;
    if (!glGetString(GL_VERSION)) {
        fin_gl_context_destroy(&c);
        return fin_error(FIN_ERR_INTERNAL, "OSMesa context has no GL version (linked -lGL before -lOSMesa?)");
    }
    *out = c;
    return FIN_OK;
}

int fin_gl_context_resize(fin_gl_context *context, int width, int height)
{
    /* exactly the size asked for: llvmpipe's pixels depend (slightly) on the buffer
     * size, so drawing into the corner of a larger one would make a figure depend on
     * the figures drawn before it */
    if (width == context->width && height == context->height)
        return FIN_OK;
    return bind_buffer(context, width, height);
}

const unsigned char *fin_gl_context_pixels(fin_gl_context *context)
{
    glFinish();
    return context->buffer;
}

void fin_gl_context_max_size(const fin_gl_context *context, int *width, int *height)
{
    *width = context->max_width;
    *height = context->max_height;
}

void fin_gl_context_destroy(fin_gl_context **context)
{
    if (!context || !*context)
        return;
    if ((*context)->context)
        OSMesaDestroyContext((*context)->context);
    fin_free((*context)->buffer);
    fin_free(*context);
    *context = NULL;
}
