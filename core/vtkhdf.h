/* vtkhdf.h: VTKHDF 1.0 UnstructuredGrid files (HDF5), the pipeline's own format.
 *
 * Layout written (what Debian 12's VTK 9.1 vtkHDFReader and ParaView open):
 *   /VTKHDF                 group, attributes Version = [1, 0] (int64),
 *                           Type = "UnstructuredGrid" (fixed-length ASCII string)
 *   /VTKHDF/NumberOfPoints, NumberOfCells, NumberOfConnectivityIds  int64 [1]
 *   /VTKHDF/Points          double [n_points][3]
 *   /VTKHDF/Offsets         int64 [n_cells+1]
 *   /VTKHDF/Connectivity    int64 [offsets[n_cells]]
 *   /VTKHDF/Types           uint8 [n_cells]
 *   /VTKHDF/PointData/<name>, /VTKHDF/CellData/<name>   int32 or double,
 *                           [tuples] or [tuples][components]
 *   /VTKHDF/FieldData/finesse_metadata   the metadata JSON text (char array)
 *   /VTKHDF/FieldData/nodeset_<name>, cellset_<name>    int64 index lists
 *   /VTKHDF attribute "finesse_space" = "LPS" or "RAS"
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#ifndef FIN_VTKHDF_H
#define FIN_VTKHDF_H

#include "mesh.h"
#include "surface_io.h"

/** Read a VTKHDF UnstructuredGrid file (one piece) into a new mesh. */
int fin_vtkhdf_read(const char *path, fin_mesh **out);
/** Write @p mesh atomically as VTKHDF, converting points to @p space. */
int fin_vtkhdf_write(const fin_mesh *mesh, const char *path, enum fin_space space);

#endif /* FIN_VTKHDF_H */
