/* surface_io.c: fin_mesh_read / fin_mesh_write, the format dispatcher (see surface_io.h).
 *
 * The format is chosen by the lower-case extension of the path
 * (fin_path_extension): .vtkhdf and .hdf (VTKHDF, vtkhdf.c), .vtk (legacy VTK,
 * vtk_legacy.c), .vtp (VTK XML PolyData, vtp.c), .stl (stl.c), .ply (ply.c).
 * Every mesh read is checked with fin_mesh_validate before it is returned.
 * The legacy .vtk writer writes ASCII here; binary is fin_vtk_legacy_write's
 * binary flag (finesse-convert --binary); .stl is written binary.
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#include "surface_io.h"

#include "fileio.h"
#include "log.h"
#include "vtkhdf.h"

#include <string.h>

#define READ_FORMATS ".vtkhdf, .hdf, .vtk, .vtp, .stl, .ply"
#define WRITE_FORMATS ".vtkhdf, .hdf, .vtk, .stl"

int fin_mesh_read(const char *path, fin_mesh **out)
{
    *out = NULL;
    const char *extension = fin_path_extension(path);
    int status;
    fin_mesh *mesh = NULL;
    if (strcmp(extension, ".vtkhdf") == 0 || strcmp(extension, ".hdf") == 0)
        status = fin_vtkhdf_read(path, &mesh);
    else if (strcmp(extension, ".vtk") == 0)
        status = fin_vtk_legacy_read(path, &mesh);
    else if (strcmp(extension, ".vtp") == 0)
        status = fin_vtp_read(path, &mesh);
    else if (strcmp(extension, ".stl") == 0)
        status = fin_stl_read(path, &mesh);
    else if (strcmp(extension, ".ply") == 0)
        status = fin_ply_read(path, &mesh);
    else
        return fin_error(FIN_ERR_USAGE, "%s: unknown mesh file extension \"%s\" (can read %s)", path,
                         extension, READ_FORMATS);
    if (status != FIN_OK) {
        fin_mesh_destroy(&mesh);
        fin_log_trace(__FILE__, __LINE__, __func__, status);
        return status;
    }
    status = fin_mesh_validate(mesh, path);
    if (status != FIN_OK) {
        fin_mesh_destroy(&mesh);
        return status;
    }
    *out = mesh;
    return FIN_OK;
}

int fin_mesh_write(const fin_mesh *mesh, const char *path, enum fin_space space)
{
    const char *extension = fin_path_extension(path);
    if (strcmp(extension, ".vtkhdf") == 0 || strcmp(extension, ".hdf") == 0)
        FIN_CALL(fin_vtkhdf_write(mesh, path, space));
    else if (strcmp(extension, ".vtk") == 0)
        FIN_CALL(fin_vtk_legacy_write(mesh, path, space, 0));
    else if (strcmp(extension, ".stl") == 0)
        FIN_CALL(fin_stl_write(mesh, path, space, 1));
    else if (strcmp(extension, ".vtp") == 0 || strcmp(extension, ".ply") == 0)
        return fin_error(FIN_ERR_USAGE, "%s: writing %s is not supported (can write %s)", path,
                         extension, WRITE_FORMATS);
    else
        return fin_error(FIN_ERR_USAGE, "%s: unknown mesh file extension \"%s\" (can write %s)", path,
                         extension, WRITE_FORMATS);
    return FIN_OK;
}
