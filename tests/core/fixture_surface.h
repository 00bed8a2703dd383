/* fixture_surface.h: the fixture surface of the reader tests (test_ply.c,
 * test_stl.c, test_vtk_legacy.c, test_vtp.c).
 *
 * The golden files in tests/core/fixtures/ (gen_fixtures.py, VTK 9.1's
 * writers) all hold this surface: 7 points, a quad (cell 0), a triangle
 * (cell 1) and a pentagon that the readers fan into triangles 2-4 from its
 * first point.  Cells have 4 ids, -1 padding the triangles.  Also the
 * frame a reader reports for a file.
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#ifndef FIN_TEST_FIXTURE_SURFACE_H
#define FIN_TEST_FIXTURE_SURFACE_H

#include "mesh.h"

#include <stdint.h>

static const double fixture_points[7][3] = {{0, 0, 0}, {1, 0, 0},   {1, 1, 0},     {0, 1, 0},
                                            {2, 0, 0.5}, {2, 1, 0.25}, {3, 0.5, -0.125}};
static const int64_t fixture_cells[5][4] = {
    {0, 1, 2, 3}, {1, 4, 5, -1}, {1, 4, 6, -1}, {1, 6, 5, -1}, {1, 5, 2, -1}};

/* The frame the reader says the file was in (metadata "input_space"), "(none)" if unsaid. */
static inline const char *input_space(const fin_mesh *m)
{
    const char *s = json_string_value(json_object_get(m->metadata, "input_space"));
    return s ? s : "(none)";
}

#endif /* FIN_TEST_FIXTURE_SURFACE_H */
