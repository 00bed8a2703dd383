/* gl_scene.c: the GL 1.x drawing of a figure scene (see gl_scene.h).
 *
 * Order: opaque surface (polygon offset when lines follow, so lines on the
 * surface win the depth test), NaN triangles, element edges, region
 * outlines (each over a white halo 2 px wider), then the semi-transparent overlay in two passes: depth only, then
 * colour with GL_LEQUAL and depth writes off, so only the overlay's front
 * layer is blended once (no order-dependent darkening where it folds).  The
 * overlay is drawn pushed back along the view by OVERLAY_DEPTH_PIXELS pixel
 * widths: where the target lies on the surface (a good fit: within a few
 * hundredths of a millimetre, two different triangulations crossing each
 * other) it would otherwise come through in stripes; it shows where it is in
 * front of the surface by more than that (the colour field gives the
 * distance itself).
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#include "gl_scene.h"

#include "log.h"

#include <GL/gl.h>

void fin_gl_scene_clear(int width, int height, const float background[3])
{
    glViewport(0, 0, width, height);
    glDisable(GL_SCISSOR_TEST);
    glClearColor(background[0], background[1], background[2], 1.0f);
    glClearDepth(1.0);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
}

#define OVERLAY_DEPTH_PIXELS 3.0

static void load_camera(const fin_gl_camera *c)
{
    glMatrixMode(GL_PROJECTION);
    glLoadIdentity();
    glOrtho(-c->half_width, c->half_width, -c->half_height, c->half_height, c->depth_near,
            c->depth_far);
    double eye[3];
    for (int i = 0; i < 3; i++)
        eye[i] = c->center[i] + c->distance * c->toward[i];
    /* view matrix: rows right, up, toward; translation -R*eye (column-major) */
    double m[16] = {0};
    for (int i = 0; i < 3; i++) {
        m[4 * i + 0] = c->right[i];
        m[4 * i + 1] = c->up[i];
        m[4 * i + 2] = c->toward[i];
    }
    m[12] = -(c->right[0] * eye[0] + c->right[1] * eye[1] + c->right[2] * eye[2]);
    m[13] = -(c->up[0] * eye[0] + c->up[1] * eye[1] + c->up[2] * eye[2]);
    m[14] = -(c->toward[0] * eye[0] + c->toward[1] * eye[1] + c->toward[2] * eye[2]);
    m[15] = 1.0;
    glMatrixMode(GL_MODELVIEW);
    glLoadIdentity();
    /* the headlight, fixed in eye space (set while the modelview is the identity) */
    const GLfloat light_position[4] = {0.0f, 0.0f, 1.0f, 0.0f};
    const GLfloat diffuse[4] = {(GLfloat)FIN_GL_DIFFUSE, (GLfloat)FIN_GL_DIFFUSE,
                                (GLfloat)FIN_GL_DIFFUSE, 1.0f};
    const GLfloat ambient[4] = {(GLfloat)FIN_GL_AMBIENT, (GLfloat)FIN_GL_AMBIENT,
                                (GLfloat)FIN_GL_AMBIENT, 1.0f};
    const GLfloat zero[4] = {0.0f, 0.0f, 0.0f, 1.0f};
    glLightfv(GL_LIGHT0, GL_POSITION, light_position);
    glLightfv(GL_LIGHT0, GL_DIFFUSE, diffuse);
    glLightfv(GL_LIGHT0, GL_AMBIENT, zero);
    glLightfv(GL_LIGHT0, GL_SPECULAR, zero);
    glLightModelfv(GL_LIGHT_MODEL_AMBIENT, ambient);
    glLightModeli(GL_LIGHT_MODEL_TWO_SIDE, GL_TRUE);
    glLoadMatrixd(m);
}

/* Material colour (ambient = diffuse = rgba), no specular or emission. */
static void set_material(const float rgba[4])
{
    const GLfloat zero[4] = {0.0f, 0.0f, 0.0f, 1.0f};
    glMaterialfv(GL_FRONT_AND_BACK, GL_AMBIENT_AND_DIFFUSE, rgba);
    glMaterialfv(GL_FRONT_AND_BACK, GL_SPECULAR, zero);
    glMaterialfv(GL_FRONT_AND_BACK, GL_EMISSION, zero);
}

static void draw_triangles(const fin_gl_surface *s)
{
    if (!s || s->n_vertices == 0 || (s->index && s->n_indices == 0))
        return;
    glEnableClientState(GL_VERTEX_ARRAY);
    glEnableClientState(GL_NORMAL_ARRAY);
    glVertexPointer(3, GL_FLOAT, 0, s->xyz);
    glNormalPointer(GL_FLOAT, 0, s->normal);
    if (s->texcoord) {
        glEnableClientState(GL_TEXTURE_COORD_ARRAY);
        glTexCoordPointer(1, GL_FLOAT, 0, s->texcoord);
    }
    if (s->index)
        glDrawElements(GL_TRIANGLES, (GLsizei)s->n_indices, GL_UNSIGNED_INT, s->index);
    else
        glDrawArrays(GL_TRIANGLES, 0, (GLsizei)s->n_vertices);
    glDisableClientState(GL_TEXTURE_COORD_ARRAY);
    glDisableClientState(GL_NORMAL_ARRAY);
    glDisableClientState(GL_VERTEX_ARRAY);
}

static void draw_lines(const fin_gl_lines *l, int supersample)
{
    if (!l || l->n_segments == 0)
        return;
    int blend = l->alpha > 0.0f && l->alpha < 1.0f;
    glColor4f(l->rgb[0], l->rgb[1], l->rgb[2], blend ? l->alpha : 1.0f);
    if (blend) {
        glEnable(GL_BLEND);
        glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
    }
    glLineWidth(l->width * (float)supersample);
    glEnableClientState(GL_VERTEX_ARRAY);
    glVertexPointer(3, GL_FLOAT, 0, l->xyz);
    glDrawArrays(GL_LINES, 0, (GLsizei)(2 * l->n_segments));
    glDisableClientState(GL_VERTEX_ARRAY);
    glDisable(GL_BLEND);
}

int fin_gl_scene_draw(const fin_gl_scene *scene, const fin_gl_camera *camera, int x, int y,
                      int width, int height, int supersample)
{
    GLuint texture = 0;
    glViewport(x, y, width, height);
    glScissor(x, y, width, height);
    glEnable(GL_SCISSOR_TEST);
    load_camera(camera);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glDepthMask(GL_TRUE);
    glDisable(GL_CULL_FACE);
    glDisable(GL_BLEND);
    glShadeModel(GL_SMOOTH);
    glEnable(GL_NORMALIZE);
    glEnable(GL_LIGHTING);
    glEnable(GL_LIGHT0);

    int has_lines = scene->edges || scene->n_outlines;
    if (has_lines) {
        glEnable(GL_POLYGON_OFFSET_FILL);
        glPolygonOffset(1.0f, 1.0f);
    }
    const fin_gl_surface *s = scene->surface;
    if (s && s->texcoord) {
        glGenTextures(1, &texture);
        glBindTexture(GL_TEXTURE_1D, texture);
        glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
        glTexImage1D(GL_TEXTURE_1D, 0, GL_RGB8, 256, 0, GL_RGB, GL_UNSIGNED_BYTE, scene->colormap);
        glTexParameteri(GL_TEXTURE_1D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
        glTexParameteri(GL_TEXTURE_1D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
        glTexParameteri(GL_TEXTURE_1D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
        glTexEnvi(GL_TEXTURE_ENV, GL_TEXTURE_ENV_MODE, GL_MODULATE);
        glEnable(GL_TEXTURE_1D);
        const float white[4] = {1.0f, 1.0f, 1.0f, 1.0f};
        set_material(white);
    } else if (s) {
        set_material(s->rgba);
    }
    draw_triangles(s);
    glDisable(GL_TEXTURE_1D);
    if (scene->nan_surface && scene->nan_surface->n_vertices) {
        set_material(scene->nan_surface->rgba);
        draw_triangles(scene->nan_surface);
    }
    glDisable(GL_POLYGON_OFFSET_FILL);

    if (has_lines) {
        glDisable(GL_LIGHTING);
        glDepthFunc(GL_LEQUAL);
        draw_lines(scene->edges, supersample);
        for (size_t i = 0; i < scene->n_outlines; i++) {
            /* a white halo 2 px wider under each outline keeps it visible on any colour */
            fin_gl_lines halo = scene->outlines[i];
            halo.rgb[0] = halo.rgb[1] = halo.rgb[2] = 1.0f;
            halo.width += 2.0f;
            draw_lines(&halo, supersample);
            draw_lines(&scene->outlines[i], supersample);
        }
        glDepthFunc(GL_LESS);
        glEnable(GL_LIGHTING);
    }

    if (scene->overlay && scene->overlay->n_vertices) {
        GLdouble view[16];
        glMatrixMode(GL_MODELVIEW);
        glGetDoublev(GL_MODELVIEW_MATRIX, view);
        glPushMatrix();
        glLoadIdentity();
        glTranslated(0.0, 0.0, -OVERLAY_DEPTH_PIXELS * 2.0 * camera->half_width / (double)width);
        glMultMatrixd(view);
        glColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
        draw_triangles(scene->overlay);
        glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
        glDepthFunc(GL_LEQUAL);
        glDepthMask(GL_FALSE);
        glEnable(GL_BLEND);
        glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
        set_material(scene->overlay->rgba);
        draw_triangles(scene->overlay);
        glDisable(GL_BLEND);
        glDepthMask(GL_TRUE);
        glDepthFunc(GL_LESS);
        glPopMatrix();
    }
    if (texture)
        glDeleteTextures(1, &texture);
    glDisable(GL_SCISSOR_TEST);
    GLenum error = glGetError();
    if (error != GL_NO_ERROR)
        return fin_error(FIN_ERR_INTERNAL, "OpenGL error 0x%04x while drawing", (unsigned)error);
    return FIN_OK;
}
