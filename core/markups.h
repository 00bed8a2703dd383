/* markups.h: 3D Slicer Markups JSON (.mrk.json) curves and point lists.
 *
 * Reads the first (or the named) markup of a file: ClosedCurve, Curve, or
 * Fiducial/PointList.  coordinateSystem LPS or RAS (converted to internal
 * LPS; default LPS), coordinateUnits mm or um (converted to mm; default mm).
 * Control points whose positionStatus is not "defined" are skipped.  Numbers
 * are read as reals whether written as 0 or 0.0 (Slicer writes 0 as an int).
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#ifndef FIN_MARKUPS_H
#define FIN_MARKUPS_H

#include <stddef.h>

enum fin_markup_type {
    FIN_MARKUP_POINT_LIST = 0,  /**< "Fiducial" or "PointList" */
    FIN_MARKUP_CURVE = 1,       /**< open "Curve" */
    FIN_MARKUP_CLOSED_CURVE = 2 /**< "ClosedCurve" */
};

typedef struct fin_markup {
    enum fin_markup_type type;
    char *name;          /**< markup name ("" if none) */
    size_t n_points;
    double *points;      /**< 3*n_points, mm, LPS */
    char **labels;       /**< n_points control point labels ("" if none) */
    char input_space[4]; /**< "LPS" or "RAS": what the file declared */
} fin_markup;

/**
 * Read markup number @p index (0 = first) of @p path.  Curves must have at
 * least 3 defined points.  Errors name the file and the control point.
 */
int fin_markup_read(const char *path, size_t index, fin_markup **out);
/** Write a markup as Slicer would (LPS, mm), atomically. */
int fin_markup_write(const fin_markup *markup, const char *path);
/** Create a markup holding a copy of @p n points (labels may be NULL). */
int fin_markup_create(enum fin_markup_type type, const char *name, size_t n, const double *points,
                      const char *const *labels, fin_markup **out);
void fin_markup_destroy(fin_markup **markup);

#endif /* FIN_MARKUPS_H */
