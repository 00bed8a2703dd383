/* surface_io.h: reading and writing meshes and surfaces in every supported format.
 *
 * Formats, chosen by extension:
 *   .vtkhdf / .hdf   VTKHDF 1.0 UnstructuredGrid (vtkhdf.h)          read + write
 *   .vtk             legacy VTK, ASCII and binary (big-endian),
 *                    POLYDATA and UNSTRUCTURED_GRID                  read + write
 *   .vtp             VTK XML PolyData: ascii, base64 binary, appended
 *                    raw and base64, zlib-compressed, UInt32/UInt64 headers  read
 *   .stl             ASCII and binary (duplicate vertices merged)     read + write
 *   .ply             ASCII, binary little and big endian              read
 * Polygons with more than 4 vertices are fan-triangulated on reading.
 * Point and cell data arrays are kept where the format holds them.
 * A "SPACE=LPS|RAS" header tag (legacy .vtk, as Slicer writes it) or a SPACE
 * field-data string (.vtp) gives the frame; none means LPS (as Slicer reads it).
 * RAS input is converted to the internal LPS frame and metadata "input_space"
 * records what the file said.
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#ifndef FIN_SURFACE_IO_H
#define FIN_SURFACE_IO_H

#include "mesh.h"

/** Output frame for writers. */
enum fin_space {
    FIN_SPACE_LPS = 0,
    FIN_SPACE_RAS = 1
};

/**
 * Read any supported file into a new mesh (validated with fin_mesh_validate).
 * Errors name @p path and the line / record / array.
 */
int fin_mesh_read(const char *path, fin_mesh **out);
/** Write @p mesh to @p path (format by extension), atomically, converting to @p space. */
int fin_mesh_write(const fin_mesh *mesh, const char *path, enum fin_space space);

/* Format-specific entry points (used by fin_mesh_read / fin_mesh_write and by tests). */
int fin_vtk_legacy_read(const char *path, fin_mesh **out);
int fin_vtk_legacy_write(const fin_mesh *mesh, const char *path, enum fin_space space, int binary);
int fin_vtp_read(const char *path, fin_mesh **out);
int fin_stl_read(const char *path, fin_mesh **out);
int fin_stl_write(const fin_mesh *mesh, const char *path, enum fin_space space, int binary);
int fin_ply_read(const char *path, fin_mesh **out);

#endif /* FIN_SURFACE_IO_H */
