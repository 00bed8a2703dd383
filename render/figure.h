/* figure.h: publication figures of a leaflet mesh (the library behind finesse-render).
 *
 * A figure is one view or a 2x2 panel of the four standard valve views of a
 * surface mesh, coloured by a point or cell field (scalars, or the magnitude
 * of vectors) through a colormap, with optional element edges, region
 * outlines, a semi-transparent target overlay, a colorbar (ticks, tick
 * labels, field name and unit) and a title.
 *
 * Views, from the annulus best-fit plane (points of the point array or node
 * set "annulus", else the mesh boundary, else all points; the normal n is
 * oriented to the atrium: away from the side the leaflets hang to where the
 * annulus is known and the mesh centroid lies clearly off its plane, else the
 * side the FE normals point to (summed area vectors); u is the
 * projection of LPS anterior (-y) on the plane, or of superior (+z) where -y
 * is nearly normal to it; r = u x n):
 *     atrial       looking along -n from the atrium, u up ("surgeon's view")
 *     ventricular  looking along +n from the ventricle, u up (mirror image)
 *     side         looking along -r, n (atrium) up
 *     side2        looking along -u, n up
 *     all          the four in a 2x2 panel (each fitted on its own)
 * Cameras are orthographic and fitted to the geometry (mesh and target).
 *
 * Antialiasing: the 3D panels are drawn at supersample x the final size and
 * box-filtered down (OSMesa has no multisampling); text is antialiased by
 * FreeType and drawn at the final size.
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#ifndef FIN_FIGURE_H
#define FIN_FIGURE_H

#include "colormap.h"
#include "gl_scene.h"
#include "image.h"
#include "mesh.h"

enum fin_render_view {
    FIN_VIEW_ATRIAL = 0,
    FIN_VIEW_VENTRICULAR = 1,
    FIN_VIEW_SIDE = 2,
    FIN_VIEW_SIDE2 = 3,
    FIN_VIEW_ALL = 4
};

/** Largest figure side (pixels); the supersampled GL buffer must stay within OSMesa's limit. */
#define FIN_FIGURE_MAX_SIZE 8192

typedef struct fin_render_options {
    const char *field;            /**< point or cell array to colour by; NULL: plain surface */
    enum fin_render_view view;    /**< default FIN_VIEW_ATRIAL */
    int width, height;            /**< pixels, default 1600x1200 */
    int fixed_range;              /**< 1: use range_min..range_max; 0: the field's min..max */
    double range_min, range_max;  /**< colour range (field units) when fixed_range */
    enum fin_colormap_id colormap;
    const fin_mesh *target;       /**< semi-transparent overlay surface, or NULL */
    int edges;                    /**< 1: draw element edges */
    const char *const *outlines;  /**< region tag names to outline (n_outlines) */
    size_t n_outlines;
    const char *title;            /**< NULL: no title */
    const char *unit;             /**< colorbar unit; NULL: from metadata "units" or the field name */
    int deformed;                 /**< -1: deformed if "displacement" exists, 0: reference, 1: deformed */
    int colorbar;                 /**< 1 (default): draw a colorbar when a field is shown */
    int supersample;              /**< antialiasing factor, default 2 (1 = none) */
} fin_render_options;

/** One 3D panel of a figure. */
typedef struct fin_render_panel {
    enum fin_render_view view;
    int x, y, width, height;      /**< viewport in the final image, pixels, top-left origin */
    fin_gl_camera camera;
    double pixels_per_mm;
} fin_render_panel;

/** What a figure shows, for tests and metadata. */
typedef struct fin_render_info {
    double range_min, range_max;  /**< colour range used */
    int field_is_cell;            /**< 1: cell field, 0: point field (when a field is shown) */
    int deformed;                 /**< 1: drawn at X + displacement */
    size_t n_triangles;
    size_t n_nan;                 /**< triangles/points without a finite value (drawn grey) */
    double annulus_normal[3];     /**< unit, to the atrium */
    size_t n_panels;
    fin_render_panel panels[4];
    int has_colorbar;
    int colorbar_x, colorbar_y, colorbar_width, colorbar_height; /**< the coloured bar, pixels */
    size_t n_ticks;
    double ticks[32];
} fin_render_info;

typedef struct fin_renderer fin_renderer;

/** Defaults: no field, atrial view, 1600x1200, automatic range, viridis, colorbar, 2x supersampling. */
void fin_render_options_default(fin_render_options *options);
/** A renderer keeps the GL context (and its compiled shaders) and the font between figures. */
int fin_renderer_create(fin_renderer **out);
void fin_renderer_destroy(fin_renderer **renderer);
/**
 * Render a figure of @p mesh into a new image.  @p info (may be NULL)
 * receives the range, layout and cameras.  Errors: FIN_ERR_USAGE for bad
 * options (size, range, unknown field or tag; the message lists the arrays
 * there are), FIN_ERR_INPUT for a mesh with nothing to draw.
 */
int fin_render_figure(fin_renderer *renderer, const fin_mesh *mesh,
                      const fin_render_options *options, fin_image **out, fin_render_info *info);
/**
 * Check @p options against @p mesh without drawing: the errors fin_render_figure
 * would give for bad options, a missing field or outline tag, an empty mesh or
 * target (so that a stage making several figures can refuse before writing any).
 */
int fin_render_check(const fin_mesh *mesh, const fin_render_options *options);
/** Final-image pixel coordinates (continuous; pixel centres at +0.5) of a point in a panel. */
void fin_render_project(const fin_render_panel *panel, const double xyz[3], double *px, double *py);
/** Parse "atrial", "ventricular", "side", "side2", "all". */
int fin_render_view_parse(const char *name, enum fin_render_view *out);
const char *fin_render_view_name(enum fin_render_view view);
/** Tick values for a colorbar over [lo, hi] (1-2-5 steps, 4-8 ticks); returns the count. */
size_t fin_render_ticks(double lo, double hi, double *ticks, size_t capacity, int *decimals);

#endif /* FIN_FIGURE_H */
