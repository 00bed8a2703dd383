/* vtkhdf.c: VTKHDF 1.0 UnstructuredGrid files (see vtkhdf.h for the layout).
 *
 * Writing: the mesh is validated first (finite coordinates and values, ids in
 * range), so that nothing is created for a bad mesh; the file is then made by
 * HDF5 under a temporary name (fin_atomic_reserve, H5Fcreate with
 * H5F_ACC_TRUNC) and renamed onto the final name only when every dataset is
 * written and the file is closed (fin_atomic_commit); any failure removes it.
 *
 * Encodings chosen so that Debian 12's VTK 9.1 vtkHDFReader (and ParaView)
 * open the file without error:
 *   - Version: int64 attribute [1, 0]; Type: fixed-length ASCII string,
 *     null-padded, no terminator stored ("UnstructuredGrid", 16 bytes).
 *   - Point and cell arrays: int arrays as 32-bit little-endian integers,
 *     real arrays as 64-bit IEEE doubles; 1 component -> rank-1 dataset
 *     [tuples], more -> rank-2 [tuples][components].  VTK 9.1 reads them as
 *     vtkIntArray / vtkDoubleArray with the same tuples and components.
 *   - Metadata: the JSON text (UTF-8, no terminating NUL) as a rank-1 uint8
 *     dataset FieldData/finesse_metadata; VTK 9.1 turns it into a
 *     vtkUnsignedCharArray of one component whose values are the bytes of the
 *     text (checked with /usr/bin/python3 and python3-vtk9 9.1.0).  Tried and
 *     rejected: a scalar HDF5 string dataset makes vtkHDFReader 9.1 fail the
 *     whole read ("String array expected dimensions one but got: 0"); an int8
 *     array comes back as vtkCharArray and would work, but UTF-8 bytes above
 *     127 turn negative there.  The reader accepts int8 and uint8.
 *   - Sets: FieldData/nodeset_<name>, cellset_<name>: rank-1 int64.
 *   - Group links are created with tracked creation order, and read back in
 *     creation order, so arrays keep the order they had in the mesh.
 *   - Frame: the points are written in the requested frame (LPS or RAS:
 *     RAS = LPS with x and y negated) and the /VTKHDF attribute
 *     "finesse_space" says which.  Real arrays of exactly 3 components are
 *     vectors (displacement, normals, directions) and are converted with the
 *     points, so that x = X + u holds in either frame.  The reader converts
 *     RAS back to LPS and records metadata "input_space".
 *
 * Reading accepts Version 1.x and 2.x (2.x keeps the UnstructuredGrid layout
 * of 1.0 for a single time step and piece; several steps or pieces are
 * refused with a message) and trusts nothing in the file: every dataset's rank, shape and class
 * are checked against the declared counts before anything is allocated; the
 * logical size of a dataset must be backed by stored bytes (at most 1032:1,
 * zlib's largest ratio, plus 1 MiB), so a file declaring 10^12 points does not
 * make us allocate terabytes; offsets must start at 0, never decrease and end
 * at the connectivity size; connectivity ids must lie in [0, n_points); cell
 * types must be triangles or quads (VTK_POLYGON with 3 or 4 points is taken
 * as one); the result passes fin_mesh_validate (finite points and values).
 * HDF5's own error stack printing is switched off; every failure is one
 * fin_error message naming the file and the dataset.
 *
 * Reference: VTK File Formats, "VTKHDF File Format", UnstructuredGrid, version 1.0
 * (https://docs.vtk.org/en/latest/design_documents/VTKFileFormats.html).
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#include "vtkhdf.h"

#include "fileio.h"
#include "log.h"

#include <errno.h>
#include <hdf5.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#define VTKHDF_ROOT "/VTKHDF"
#define METADATA_NAME "finesse_metadata"
#define NODESET_PREFIX "nodeset_"
#define CELLSET_PREFIX "cellset_"
/* zlib cannot compress better than about 1032:1; allow that plus 1 MiB. */
#define MAX_COMPRESSION_RATIO 1032.0
#define STORAGE_SLACK_BYTES (1024.0 * 1024.0)

/** Switch off HDF5's automatic printing of its error stack (we report once). */
static void hdf5_quiet(void)
{
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
}

/** 1 if a real array of @p components values per tuple is converted as a vector. */
static int is_vector_array(const fin_array *array)
{
    return array->type == FIN_ARRAY_REAL && array->components == 3;
}

/* ======================================================================== */
/* Writing                                                                  */
/* ======================================================================== */

/** Free text made by json_dumps with jansson's own allocator. */
static void json_text_free(char *text)
{
    json_malloc_t allocate = NULL;
    json_free_t release = NULL;
    json_get_alloc_funcs(&allocate, &release);
    if (text && release)
        release(text);
}

/** "{}" allocated as json_dumps would (for a mesh without a metadata object). */
static char *json_dumps_empty_object(void)
{
    json_t *empty = json_object();
    char *text = empty ? json_dumps(empty, JSON_COMPACT) : NULL;
    json_decref(empty);
    return text;
}

/** Create a group with tracked (and indexed) link creation order. */
static int create_group(hid_t parent, const char *name, const char *path, const char *full,
                        hid_t *out)
{
    hid_t gcpl = H5Pcreate(H5P_GROUP_CREATE);
    hid_t group = -1;
    if (gcpl >= 0 && H5Pset_link_creation_order(gcpl, H5P_CRT_ORDER_TRACKED | H5P_CRT_ORDER_INDEXED) >= 0)
        group = H5Gcreate2(parent, name, H5P_DEFAULT, gcpl, H5P_DEFAULT);
    if (gcpl >= 0)
        H5Pclose(gcpl);
    if (group < 0)
        return fin_error(FIN_ERR_IO, "%s: cannot create group %s", path, full);
    *out = group;
    return FIN_OK;
}

/** Write a rank-1 or rank-2 dataset @p name under @p parent. */
static int write_dataset(hid_t parent, const char *name, hid_t file_type, hid_t memory_type,
                         int rank, const hsize_t *dims, const void *data, const char *path,
                         const char *group_name)
{
    int status = FIN_OK;
    hid_t space = -1, dataset = -1;
    space = H5Screate_simple(rank, dims, NULL);
    if (space >= 0)
        dataset = H5Dcreate2(parent, name, file_type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    hsize_t count = dims[0] * (rank > 1 ? dims[1] : 1);
    if (dataset < 0 || (count > 0 && H5Dwrite(dataset, memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0))
        status = fin_error(FIN_ERR_IO, "%s: cannot write dataset %s/%s", path, group_name, name);
    if (dataset >= 0 && H5Dclose(dataset) < 0 && status == FIN_OK)
        status = fin_error(FIN_ERR_IO, "%s: cannot write dataset %s/%s", path, group_name, name);
    if (space >= 0)
        H5Sclose(space);
    return status;
}

/** Write an attribute of @p n int64 values. */
static int write_attribute_int64(hid_t object, const char *name, size_t n, const int64_t *values,
                                 const char *path)
{
    int status = FIN_OK;
    hsize_t dims[1] = {n};
    hid_t space = H5Screate_simple(1, dims, NULL);
    hid_t attribute = -1;
    if (space >= 0)
        attribute = H5Acreate2(object, name, H5T_STD_I64LE, space, H5P_DEFAULT, H5P_DEFAULT);
    if (attribute < 0 || H5Awrite(attribute, H5T_NATIVE_INT64, values) < 0)
        status = fin_error(FIN_ERR_IO, "%s: cannot write attribute " VTKHDF_ROOT "/%s", path, name);
    if (attribute >= 0)
        H5Aclose(attribute);
    if (space >= 0)
        H5Sclose(space);
    return status;
}

/** Write a scalar fixed-length, null-padded ASCII string attribute. */
static int write_attribute_string(hid_t object, const char *name, const char *text, const char *path)
{
    int status = FIN_OK;
    hid_t type = H5Tcopy(H5T_C_S1);
    hid_t space = H5Screate(H5S_SCALAR);
    hid_t attribute = -1;
    if (type >= 0 && space >= 0 && H5Tset_size(type, strlen(text)) >= 0 &&
        H5Tset_strpad(type, H5T_STR_NULLPAD) >= 0 && H5Tset_cset(type, H5T_CSET_ASCII) >= 0)
        attribute = H5Acreate2(object, name, type, space, H5P_DEFAULT, H5P_DEFAULT);
    if (attribute < 0 || H5Awrite(attribute, type, text) < 0)
        status = fin_error(FIN_ERR_IO, "%s: cannot write attribute " VTKHDF_ROOT "/%s", path, name);
    if (attribute >= 0)
        H5Aclose(attribute);
    if (space >= 0)
        H5Sclose(space);
    if (type >= 0)
        H5Tclose(type);
    return status;
}

/** A name HDF5 can hold as one link: not empty, no '/', not "." */
static int check_link_name(const char *name, const char *kind, const char *path)
{
    if (!name || !name[0] || strchr(name, '/') || strcmp(name, ".") == 0)
        return fin_error(FIN_ERR_INPUT, "%s: %s name \"%s\" cannot be stored in VTKHDF "
                         "(empty, \".\" or containing '/')", path, kind, name ? name : "");
    return FIN_OK;
}

/** Negate x and y of @p n 3-vectors in place (LPS <-> RAS). */
static void negate_xy(double *xyz, size_t n)
{
    for (size_t i = 0; i < n; i++) {
        xyz[3 * i] = -xyz[3 * i];
        xyz[3 * i + 1] = -xyz[3 * i + 1];
    }
}

/** A copy of @p n 3-vectors in the other frame (x, y negated); NULL when out of memory. */
static double *ras_copy(const double *xyz, size_t n)
{
    double *copy = fin_malloc(3 * n * sizeof *copy);
    if (copy && n) {
        memcpy(copy, xyz, 3 * n * sizeof *copy);
        negate_xy(copy, n);
    }
    return copy;
}

/** Write one point or cell array; vectors are converted to RAS when asked. */
static int write_array(hid_t group, const fin_array *array, enum fin_space space, const char *path,
                       const char *group_name)
{
    int status = FIN_OK;
    double *converted = NULL;
    hsize_t dims[2] = {array->tuples, (hsize_t)array->components};
    int rank = array->components == 1 ? 1 : 2;
    FIN_TRY(check_link_name(array->name, "array", path));
    if (array->type == FIN_ARRAY_INT) {
        FIN_TRY(write_dataset(group, array->name, H5T_STD_I32LE, H5T_NATIVE_INT, rank, dims,
                              array->ints, path, group_name));
    } else {
        const double *values = array->reals;
        if (space == FIN_SPACE_RAS && is_vector_array(array)) {
            converted = ras_copy(array->reals, array->tuples);
            if (!converted) {
                status = fin_error(FIN_ERR_MEMORY, "%s: out of memory converting array %s", path,
                                   array->name);
                goto cleanup;
            }
            values = converted;
        }
        FIN_TRY(write_dataset(group, array->name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, rank, dims,
                              values, path, group_name));
    }
cleanup:
    fin_free(converted);
    return status;
}

/** Write the sets of @p list as FieldData/<prefix><name>. */
static int write_sets(hid_t group, const fin_set_list *list, const char *prefix, const char *path)
{
    for (size_t i = 0; i < list->count; i++) {
        const fin_set *set = list->items[i];
        FIN_CALL(check_link_name(set->name, "set", path));
        size_t length = strlen(prefix) + strlen(set->name) + 1;
        char *name = fin_malloc(length);
        if (!name)
            return fin_error(FIN_ERR_MEMORY, "%s: out of memory", path);
        snprintf(name, length, "%s%s", prefix, set->name);
        hsize_t dims[1] = {set->count};
        int status = write_dataset(group, name, H5T_STD_I64LE, H5T_NATIVE_INT64, 1, dims, set->ids,
                                   path, VTKHDF_ROOT "/FieldData");
        fin_free(name);
        FIN_CALL(status);
    }
    return FIN_OK;
}

/** Write everything into the open file @p file (named @p path in messages). */
static int write_contents(hid_t file, const fin_mesh *mesh, enum fin_space space, const char *path)
{
    int status = FIN_OK;
    hid_t root = -1, point_data = -1, cell_data = -1, field_data = -1;
    double *points = NULL;
    char *text = NULL;
    const char *field = VTKHDF_ROOT "/FieldData";

    FIN_TRY(create_group(file, "VTKHDF", path, VTKHDF_ROOT, &root));
    const int64_t version[2] = {1, 0};
    FIN_TRY(write_attribute_int64(root, "Version", 2, version, path));
    FIN_TRY(write_attribute_string(root, "Type", "UnstructuredGrid", path));
    FIN_TRY(write_attribute_string(root, "finesse_space", space == FIN_SPACE_RAS ? "RAS" : "LPS", path));

    size_t n_connectivity = (size_t)mesh->offsets[mesh->n_cells];
    const int64_t counts[3] = {(int64_t)mesh->n_points, (int64_t)mesh->n_cells, (int64_t)n_connectivity};
    const char *count_names[3] = {"NumberOfPoints", "NumberOfCells", "NumberOfConnectivityIds"};
    hsize_t one[1] = {1};
    for (int k = 0; k < 3; k++)
        FIN_TRY(write_dataset(root, count_names[k], H5T_STD_I64LE, H5T_NATIVE_INT64, 1, one,
                              &counts[k], path, VTKHDF_ROOT));

    const double *xyz = mesh->points;
    if (space == FIN_SPACE_RAS) {
        points = ras_copy(mesh->points, mesh->n_points);
        if (!points) {
            status = fin_error(FIN_ERR_MEMORY, "%s: out of memory for %zu points", path, mesh->n_points);
            goto cleanup;
        }
        xyz = points;
    }
    hsize_t point_dims[2] = {mesh->n_points, 3};
    FIN_TRY(write_dataset(root, "Points", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, 2, point_dims, xyz,
                          path, VTKHDF_ROOT));
    hsize_t offset_dims[1] = {mesh->n_cells + 1};
    FIN_TRY(write_dataset(root, "Offsets", H5T_STD_I64LE, H5T_NATIVE_INT64, 1, offset_dims,
                          mesh->offsets, path, VTKHDF_ROOT));
    hsize_t connectivity_dims[1] = {n_connectivity};
    FIN_TRY(write_dataset(root, "Connectivity", H5T_STD_I64LE, H5T_NATIVE_INT64, 1,
                          connectivity_dims, mesh->connectivity, path, VTKHDF_ROOT));
    hsize_t type_dims[1] = {mesh->n_cells};
    FIN_TRY(write_dataset(root, "Types", H5T_STD_U8LE, H5T_NATIVE_UCHAR, 1, type_dims,
                          mesh->cell_types, path, VTKHDF_ROOT));

    FIN_TRY(create_group(root, "PointData", path, VTKHDF_ROOT "/PointData", &point_data));
    for (size_t i = 0; i < mesh->point_data.count; i++)
        FIN_TRY(write_array(point_data, mesh->point_data.items[i], space, path, VTKHDF_ROOT "/PointData"));
    FIN_TRY(create_group(root, "CellData", path, VTKHDF_ROOT "/CellData", &cell_data));
    for (size_t i = 0; i < mesh->cell_data.count; i++)
        FIN_TRY(write_array(cell_data, mesh->cell_data.items[i], space, path, VTKHDF_ROOT "/CellData"));

    FIN_TRY(create_group(root, "FieldData", path, field, &field_data));
    text = mesh->metadata ? json_dumps(mesh->metadata, JSON_COMPACT | JSON_SORT_KEYS) : NULL;
    if (!text && !mesh->metadata)
        text = json_dumps_empty_object();
    if (!text) {
        status = fin_error(FIN_ERR_MEMORY, "%s: cannot encode the metadata as JSON", path);
        goto cleanup;
    }
    hsize_t text_dims[1] = {strlen(text)};
    FIN_TRY(write_dataset(field_data, METADATA_NAME, H5T_STD_U8LE, H5T_NATIVE_UCHAR, 1, text_dims,
                          text, path, field));
    FIN_TRY(write_sets(field_data, &mesh->node_sets, NODESET_PREFIX, path));
    FIN_TRY(write_sets(field_data, &mesh->cell_sets, CELLSET_PREFIX, path));

cleanup:
    json_text_free(text);
    fin_free(points);
    if (field_data >= 0)
        H5Gclose(field_data);
    if (cell_data >= 0)
        H5Gclose(cell_data);
    if (point_data >= 0)
        H5Gclose(point_data);
    if (root >= 0)
        H5Gclose(root);
    return status;
}

int fin_vtkhdf_write(const fin_mesh *mesh, const char *path, enum fin_space space)
{
    int status = FIN_OK;
    fin_atomic_file output = {0};
    hid_t file = -1;
    hdf5_quiet();
    /* Refuse a bad mesh (NaN, ids out of range) before anything is created. */
    FIN_TRY(fin_mesh_validate(mesh, path));
    if (space != FIN_SPACE_LPS && space != FIN_SPACE_RAS) {
        status = fin_error(FIN_ERR_INTERNAL, "%s: unknown output space %d", path, (int)space);
        goto cleanup;
    }
    FIN_TRY(fin_atomic_reserve(path, &output));
    file = H5Fcreate(output.temp_path, H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    if (file < 0) {
        status = fin_error(FIN_ERR_IO, "%s: HDF5 cannot create the file", path);
        goto cleanup;
    }
    FIN_TRY(write_contents(file, mesh, space, path));
    herr_t closed = H5Fclose(file);
    file = -1;
    if (closed < 0) {
        status = fin_error(FIN_ERR_IO, "%s: HDF5 cannot finish writing the file", path);
        goto cleanup;
    }
    FIN_TRY(fin_atomic_commit(&output));
cleanup:
    if (file >= 0)
        H5Fclose(file);
    if (status != FIN_OK)
        fin_atomic_abort(&output);
    return status;
}

/* ======================================================================== */
/* Reading                                                                  */
/* ======================================================================== */

/** What the reader needs to know about one open dataset. */
typedef struct dataset_info {
    hid_t id;
    int rank;
    hsize_t dims[2];
    H5T_class_t type_class;
    size_t type_size;
} dataset_info;

static void dataset_close(dataset_info *info)
{
    if (info->id >= 0)
        H5Dclose(info->id);
    info->id = -1;
}

/** 1 if link @p name of @p group leads to a dataset (not a group or a dangling link). */
static int is_dataset(hid_t group, const char *name)
{
    if (H5Lexists(group, name, H5P_DEFAULT) <= 0 || H5Oexists_by_name(group, name, H5P_DEFAULT) <= 0)
        return 0;
    hid_t object = H5Oopen(group, name, H5P_DEFAULT);
    if (object < 0)
        return 0;
    int yes = H5Iget_type(object) == H5I_DATASET;
    H5Oclose(object);
    return yes;
}

/**
 * Open dataset @p name of @p group (named @p group_name in messages) and
 * read its shape.  Only ranks 1 and 2 are accepted.
 */
static int dataset_open(hid_t group, const char *name, const char *path, const char *group_name,
                        dataset_info *info)
{
    memset(info, 0, sizeof *info);
    info->id = -1;
    if (H5Lexists(group, name, H5P_DEFAULT) <= 0)
        return fin_error(FIN_ERR_FORMAT, "%s: missing dataset %s/%s", path, group_name, name);
    if (!is_dataset(group, name))
        return fin_error(FIN_ERR_FORMAT, "%s: %s/%s is not a dataset", path, group_name, name);
    info->id = H5Dopen2(group, name, H5P_DEFAULT);
    if (info->id < 0)
        return fin_error(FIN_ERR_FORMAT, "%s: cannot open dataset %s/%s", path, group_name, name);
    int status = FIN_OK;
    hid_t space = H5Dget_space(info->id);
    hid_t type = H5Dget_type(info->id);
    int rank = space >= 0 ? H5Sget_simple_extent_ndims(space) : -1;
    if (space < 0 || type < 0 || rank < 0) {
        status = fin_error(FIN_ERR_FORMAT, "%s: cannot read the shape of dataset %s/%s", path,
                           group_name, name);
    } else if (rank < 1 || rank > 2) {
        status = fin_error(FIN_ERR_FORMAT, "%s: dataset %s/%s has rank %d (expected 1 or 2)", path,
                           group_name, name, rank);
    } else {
        info->rank = rank;
        info->dims[1] = 1;
        H5Sget_simple_extent_dims(space, info->dims, NULL);
        info->type_class = H5Tget_class(type);
        info->type_size = H5Tget_size(type);
    }
    if (type >= 0)
        H5Tclose(type);
    if (space >= 0)
        H5Sclose(space);
    if (status != FIN_OK)
        dataset_close(info);
    return status;
}

/**
 * Check that @p count values of @p value_size bytes are sane to allocate:
 * no overflow, and backed by the bytes the dataset really stores.
 */
static int dataset_check_size(const dataset_info *info, size_t value_size, const char *path,
                              const char *group_name, const char *name)
{
    hsize_t count = info->dims[0] * info->dims[1];
    if ((info->dims[1] && info->dims[0] > (hsize_t)SIZE_MAX / info->dims[1]) ||
        count > (hsize_t)(SIZE_MAX / 8 / (value_size ? value_size : 1)))
        return fin_error(FIN_ERR_FORMAT, "%s: dataset %s/%s: size %llu x %llu is too large", path,
                         group_name, name, (unsigned long long)info->dims[0],
                         (unsigned long long)info->dims[1]);
    double logical = (double)count * (double)(info->type_size ? info->type_size : 1);
    double stored = (double)H5Dget_storage_size(info->id);
    if (logical > stored * MAX_COMPRESSION_RATIO + STORAGE_SLACK_BYTES)
        return fin_error(FIN_ERR_FORMAT, "%s: dataset %s/%s declares %llu values but stores only "
                         "%.0f bytes", path, group_name, name, (unsigned long long)count, stored);
    return FIN_OK;
}

/** Read the whole dataset as @p memory_type into a new buffer of @p value_size bytes per value. */
static int dataset_read(const dataset_info *info, hid_t memory_type, size_t value_size,
                        const char *path, const char *group_name, const char *name, void **out)
{
    *out = NULL;
    FIN_CALL(dataset_check_size(info, value_size, path, group_name, name));
    size_t count = (size_t)(info->dims[0] * info->dims[1]);
    void *buffer = fin_malloc(count * value_size);
    if (!buffer)
        return fin_error(FIN_ERR_MEMORY, "%s: out of memory reading dataset %s/%s (%zu values)",
                         path, group_name, name, count);
    if (count > 0 && H5Dread(info->id, memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, buffer) < 0) {
        fin_free(buffer);
        return fin_error(FIN_ERR_FORMAT, "%s: cannot read dataset %s/%s", path, group_name, name);
    }
    *out = buffer;
    return FIN_OK;
}

/**
 * Read an integer dataset of @p group as int64.  @p expected (or -1 for any)
 * is the number of values it must have; @p count receives what it has.
 */
static int read_int64_dataset(hid_t group, const char *name, const char *path, const char *group_name,
                              long long expected, int64_t **out, size_t *count)
{
    int status = FIN_OK;
    dataset_info info;
    *out = NULL;
    FIN_TRY(dataset_open(group, name, path, group_name, &info));
    if (info.rank != 1 && !(info.rank == 2 && info.dims[1] == 1)) {
        status = fin_error(FIN_ERR_FORMAT, "%s: dataset %s/%s must be one-dimensional", path,
                           group_name, name);
        goto cleanup;
    }
    if (info.type_class != H5T_INTEGER) {
        status = fin_error(FIN_ERR_FORMAT, "%s: dataset %s/%s must hold integers", path, group_name, name);
        goto cleanup;
    }
    if (expected >= 0 && info.dims[0] != (hsize_t)expected) {
        status = fin_error(FIN_ERR_FORMAT, "%s: dataset %s/%s has %llu values, expected %lld", path,
                           group_name, name, (unsigned long long)info.dims[0], expected);
        goto cleanup;
    }
    FIN_TRY(dataset_read(&info, H5T_NATIVE_INT64, sizeof(int64_t), path, group_name, name, (void **)out));
    *count = (size_t)info.dims[0];
cleanup:
    dataset_close(&info);
    return status;
}

/** Read a scalar count dataset (NumberOfPoints, ...): one piece only. */
static int read_count(hid_t root, const char *name, const char *path, size_t *count)
{
    int64_t *values = NULL;
    size_t n = 0;
    FIN_CALL(read_int64_dataset(root, name, path, VTKHDF_ROOT, -1, &values, &n));
    int status = FIN_OK;
    if (n != 1)
        status = fin_error(FIN_ERR_FORMAT, "%s: dataset " VTKHDF_ROOT "/%s has %zu values: only "
                           "files of one piece are supported", path, name, n);
    else if (values[0] < 0)
        status = fin_error(FIN_ERR_FORMAT, "%s: dataset " VTKHDF_ROOT "/%s is negative (%lld)", path,
                           name, (long long)values[0]);
    else
        *count = (size_t)values[0];
    fin_free(values);
    return status;
}

/** Read a string attribute (fixed or variable length) into @p text (at most @p size bytes). */
static int read_attribute_string(hid_t object, const char *name, char *text, size_t size,
                                 const char *path)
{
    int status = FIN_OK;
    hid_t attribute = H5Aopen(object, name, H5P_DEFAULT);
    hid_t type = attribute >= 0 ? H5Aget_type(attribute) : -1;
    hid_t space = attribute >= 0 ? H5Aget_space(attribute) : -1;
    text[0] = '\0';
    if (attribute < 0 || type < 0 || space < 0 || H5Tget_class(type) != H5T_STRING ||
        H5Sget_simple_extent_npoints(space) != 1) {
        status = fin_error(FIN_ERR_FORMAT, "%s: attribute " VTKHDF_ROOT "/%s is not one string", path, name);
        goto cleanup;
    }
    if (H5Tis_variable_str(type) > 0) {
        char *value = NULL;
        hid_t memory = H5Tcopy(H5T_C_S1);
        H5Tset_size(memory, H5T_VARIABLE);
        if (H5Aread(attribute, memory, &value) < 0 || !value)
            status = fin_error(FIN_ERR_FORMAT, "%s: cannot read attribute " VTKHDF_ROOT "/%s", path, name);
        else
            snprintf(text, size, "%s", value);
        if (value)
            H5free_memory(value);
        H5Tclose(memory);
    } else {
        size_t length = H5Tget_size(type);
        if (length == 0 || length >= size) {
            status = fin_error(FIN_ERR_FORMAT, "%s: attribute " VTKHDF_ROOT "/%s is %zu bytes long",
                               path, name, length);
            goto cleanup;
        }
        char buffer[256] = {0};
        if (H5Aread(attribute, type, buffer) < 0) {
            status = fin_error(FIN_ERR_FORMAT, "%s: cannot read attribute " VTKHDF_ROOT "/%s", path, name);
            goto cleanup;
        }
        buffer[length] = '\0';
        snprintf(text, size, "%s", buffer);
    }
    /* strip space padding (H5T_STR_SPACEPAD) */
    for (size_t n = strlen(text); n > 0 && text[n - 1] == ' '; n--)
        text[n - 1] = '\0';
cleanup:
    if (space >= 0)
        H5Sclose(space);
    if (type >= 0)
        H5Tclose(type);
    if (attribute >= 0)
        H5Aclose(attribute);
    return status;
}

/** Check the /VTKHDF group's Version and Type attributes. */
static int check_header(hid_t root, const char *path)
{
    if (H5Aexists(root, "Version") <= 0)
        return fin_error(FIN_ERR_FORMAT, "%s: " VTKHDF_ROOT " has no Version attribute", path);
    int status = FIN_OK;
    hid_t attribute = H5Aopen(root, "Version", H5P_DEFAULT);
    hid_t type = attribute >= 0 ? H5Aget_type(attribute) : -1;
    hid_t space = attribute >= 0 ? H5Aget_space(attribute) : -1;
    int64_t version[2] = {0, 0};
    if (attribute < 0 || type < 0 || space < 0 || H5Tget_class(type) != H5T_INTEGER ||
        H5Sget_simple_extent_npoints(space) != 2 || H5Aread(attribute, H5T_NATIVE_INT64, version) < 0)
        status = fin_error(FIN_ERR_FORMAT, "%s: attribute " VTKHDF_ROOT "/Version is not two integers", path);
    else if (version[0] != 1 && version[0] != 2)
        status = fin_error(FIN_ERR_FORMAT, "%s: VTKHDF version %lld.%lld is not supported (1.x and 2.x "
                           "UnstructuredGrid only)", path, (long long)version[0], (long long)version[1]);
    if (space >= 0)
        H5Sclose(space);
    if (type >= 0)
        H5Tclose(type);
    if (attribute >= 0)
        H5Aclose(attribute);
    FIN_CALL(status);
    if (H5Aexists(root, "Type") <= 0)
        return fin_error(FIN_ERR_FORMAT, "%s: " VTKHDF_ROOT " has no Type attribute", path);
    char kind[64];
    FIN_CALL(read_attribute_string(root, "Type", kind, sizeof kind, path));
    if (strcmp(kind, "UnstructuredGrid") != 0)
        return fin_error(FIN_ERR_FORMAT, "%s: VTKHDF Type \"%s\" is not supported (UnstructuredGrid only)",
                         path, kind);
    return FIN_OK;
}

/** Read the points (must be [n_points][3] reals) into the mesh. */
static int read_points(hid_t root, size_t n_points, const char *path, fin_mesh *mesh)
{
    int status = FIN_OK;
    dataset_info info;
    FIN_TRY(dataset_open(root, "Points", path, VTKHDF_ROOT, &info));
    if (info.rank != 2 || info.dims[1] != 3 || info.dims[0] != (hsize_t)n_points) {
        status = fin_error(FIN_ERR_FORMAT, "%s: dataset " VTKHDF_ROOT "/Points has shape [%llu][%llu], "
                           "expected [%zu][3] (NumberOfPoints)", path, (unsigned long long)info.dims[0],
                           info.rank == 2 ? (unsigned long long)info.dims[1] : 0ULL, n_points);
        goto cleanup;
    }
    if (info.type_class != H5T_FLOAT && info.type_class != H5T_INTEGER) {
        status = fin_error(FIN_ERR_FORMAT, "%s: dataset " VTKHDF_ROOT "/Points must hold numbers", path);
        goto cleanup;
    }
    double *points = NULL;
    FIN_TRY(dataset_read(&info, H5T_NATIVE_DOUBLE, sizeof(double), path, VTKHDF_ROOT, "Points",
                         (void **)&points));
    fin_free(mesh->points);
    mesh->points = points;
    mesh->n_points = n_points;
    for (size_t k = 0; k < 3 * n_points; k++)
        if (!isfinite(points[k])) {
            status = fin_error(FIN_ERR_INPUT, "%s: " VTKHDF_ROOT "/Points: point %zu: coordinate is "
                               "not finite", path, k / 3);
            goto cleanup;
        }
cleanup:
    dataset_close(&info);
    return status;
}

/** Read Offsets, Connectivity and Types and add the cells to the mesh. */
static int read_cells(hid_t root, size_t n_cells, size_t n_connectivity, const char *path,
                      fin_mesh *mesh)
{
    int status = FIN_OK;
    int64_t *offsets = NULL, *connectivity = NULL;
    unsigned char *types = NULL;
    size_t n = 0;
    dataset_info info;
    info.id = -1;
    if (n_cells >= (size_t)LLONG_MAX || n_connectivity >= (size_t)LLONG_MAX) {
        status = fin_error(FIN_ERR_FORMAT, "%s: cell counts too large", path);
        goto cleanup;
    }
    FIN_TRY(read_int64_dataset(root, "Offsets", path, VTKHDF_ROOT, (long long)n_cells + 1, &offsets, &n));
    FIN_TRY(read_int64_dataset(root, "Connectivity", path, VTKHDF_ROOT, (long long)n_connectivity,
                               &connectivity, &n));
    FIN_TRY(dataset_open(root, "Types", path, VTKHDF_ROOT, &info));
    if (info.rank != 1 || info.dims[0] != (hsize_t)n_cells || info.type_class != H5T_INTEGER) {
        status = fin_error(FIN_ERR_FORMAT, "%s: dataset " VTKHDF_ROOT "/Types must be %zu integers "
                           "(NumberOfCells)", path, n_cells);
        goto cleanup;
    }
    FIN_TRY(dataset_read(&info, H5T_NATIVE_UCHAR, 1, path, VTKHDF_ROOT, "Types", (void **)&types));

    if (offsets[0] != 0) {
        status = fin_error(FIN_ERR_FORMAT, "%s: " VTKHDF_ROOT "/Offsets: first offset is %lld, not 0",
                           path, (long long)offsets[0]);
        goto cleanup;
    }
    for (size_t c = 0; c < n_cells; c++)
        if (offsets[c + 1] < offsets[c]) {
            status = fin_error(FIN_ERR_FORMAT, "%s: " VTKHDF_ROOT "/Offsets: offset %zu (%lld) is less "
                               "than offset %zu (%lld)", path, c + 1, (long long)offsets[c + 1], c,
                               (long long)offsets[c]);
            goto cleanup;
        }
    if (offsets[n_cells] != (int64_t)n_connectivity) {
        status = fin_error(FIN_ERR_FORMAT, "%s: " VTKHDF_ROOT "/Offsets: last offset %lld differs from "
                           "NumberOfConnectivityIds %zu", path, (long long)offsets[n_cells], n_connectivity);
        goto cleanup;
    }
    for (size_t k = 0; k < n_connectivity; k++)
        if (connectivity[k] < 0 || (uint64_t)connectivity[k] >= (uint64_t)mesh->n_points) {
            status = fin_error(FIN_ERR_FORMAT, "%s: " VTKHDF_ROOT "/Connectivity: entry %zu: point id "
                               "%lld out of range [0, %zu)", path, k, (long long)connectivity[k],
                               mesh->n_points);
            goto cleanup;
        }
    for (size_t c = 0; c < n_cells; c++) {
        size_t size = (size_t)(offsets[c + 1] - offsets[c]);
        int type = types[c];
        if (type == 7 && size == 3) /* VTK_POLYGON of 3 or 4 points */
            type = FIN_CELL_TRIANGLE;
        else if (type == 7 && size == 4)
            type = FIN_CELL_QUAD;
        if (!((type == FIN_CELL_TRIANGLE && size == 3) || (type == FIN_CELL_QUAD && size == 4))) {
            status = fin_error(FIN_ERR_FORMAT, "%s: " VTKHDF_ROOT "/Types: cell %zu has VTK type %d with "
                               "%zu points (only triangles and quads are supported)", path, c,
                               (int)types[c], size);
            goto cleanup;
        }
        FIN_TRY(fin_mesh_add_cell(mesh, (enum fin_cell_type)type, size, connectivity + offsets[c]));
    }
cleanup:
    dataset_close(&info);
    fin_free(offsets);
    fin_free(connectivity);
    fin_free(types);
    return status;
}

/** Names of the datasets of a group, in creation order when the group tracks it. */
typedef struct name_list {
    size_t count;
    char **names;
    int failed;
} name_list;

static herr_t collect_name(hid_t group, const char *name, const H5L_info_t *info, void *data)
{
    (void)info;
    name_list *list = data;
    char **names = fin_realloc_array(list->names, list->count + 1, sizeof *names);
    char *copy = fin_strdup(name);
    if (!names || !copy) {
        if (names)
            list->names = names;
        fin_free(copy);
        list->failed = 1;
        return -1;
    }
    list->names = names;
    list->names[list->count++] = copy;
    (void)group;
    return 0;
}

static void name_list_clear(name_list *list)
{
    for (size_t i = 0; i < list->count; i++)
        fin_free(list->names[i]);
    fin_free(list->names);
    memset(list, 0, sizeof *list);
}

static int list_group(hid_t group, const char *path, const char *group_name, name_list *list)
{
    memset(list, 0, sizeof *list);
    hsize_t index = 0;
    herr_t result = H5Literate(group, H5_INDEX_CRT_ORDER, H5_ITER_INC, &index, collect_name, list);
    if (result < 0 && !list->failed) {
        /* no creation-order index: fall back to name order */
        name_list_clear(list);
        index = 0;
        result = H5Literate(group, H5_INDEX_NAME, H5_ITER_INC, &index, collect_name, list);
    }
    if (list->failed) {
        name_list_clear(list);
        return fin_error(FIN_ERR_MEMORY, "%s: out of memory listing %s", path, group_name);
    }
    if (result < 0) {
        name_list_clear(list);
        return fin_error(FIN_ERR_FORMAT, "%s: cannot list group %s", path, group_name);
    }
    return FIN_OK;
}

/** Read one point/cell array dataset into the mesh. */
static int read_array(hid_t group, const char *name, int is_point, const char *path,
                      const char *group_name, fin_mesh *mesh)
{
    int status = FIN_OK;
    dataset_info info;
    void *buffer = NULL;
    size_t tuples = is_point ? mesh->n_points : mesh->n_cells;
    FIN_TRY(dataset_open(group, name, path, group_name, &info));
    if (info.dims[0] != (hsize_t)tuples) {
        status = fin_error(FIN_ERR_FORMAT, "%s: dataset %s/%s has %llu tuples, expected %zu (%s)", path,
                           group_name, name, (unsigned long long)info.dims[0], tuples,
                           is_point ? "NumberOfPoints" : "NumberOfCells");
        goto cleanup;
    }
    if (info.dims[1] < 1 || info.dims[1] > 1024) {
        status = fin_error(FIN_ERR_FORMAT, "%s: dataset %s/%s has %llu components (1 to 1024 supported)",
                           path, group_name, name, (unsigned long long)info.dims[1]);
        goto cleanup;
    }
    int components = (int)info.dims[1];
    size_t values = tuples * (size_t)components;
    fin_array *array = NULL;
    if (info.type_class == H5T_INTEGER) {
        FIN_TRY(dataset_read(&info, H5T_NATIVE_INT64, sizeof(int64_t), path, group_name, name, &buffer));
        const int64_t *v = buffer;
        for (size_t k = 0; k < values; k++)
            if (v[k] < INT_MIN || v[k] > INT_MAX) {
                status = fin_error(FIN_ERR_FORMAT, "%s: dataset %s/%s: tuple %zu: value %lld does not fit "
                                   "a 32-bit int", path, group_name, name, k / (size_t)components,
                                   (long long)v[k]);
                goto cleanup;
            }
        FIN_TRY(is_point ? fin_mesh_add_point_array(mesh, name, FIN_ARRAY_INT, components, &array)
                         : fin_mesh_add_cell_array(mesh, name, FIN_ARRAY_INT, components, &array));
        for (size_t k = 0; k < values; k++)
            array->ints[k] = (int)v[k];
    } else if (info.type_class == H5T_FLOAT) {
        FIN_TRY(dataset_read(&info, H5T_NATIVE_DOUBLE, sizeof(double), path, group_name, name, &buffer));
        const double *v = buffer;
        for (size_t k = 0; k < values; k++)
            if (!isfinite(v[k])) {
                status = fin_error(FIN_ERR_INPUT, "%s: dataset %s/%s: tuple %zu is not finite", path,
                                   group_name, name, k / (size_t)components);
                goto cleanup;
            }
        FIN_TRY(is_point ? fin_mesh_add_point_array(mesh, name, FIN_ARRAY_REAL, components, &array)
                         : fin_mesh_add_cell_array(mesh, name, FIN_ARRAY_REAL, components, &array));
        memcpy(array->reals, v, values * sizeof *v);
    } else {
        fin_verbose("%s: skipping dataset %s/%s (neither integers nor reals)", path, group_name, name);
    }
cleanup:
    fin_free(buffer);
    dataset_close(&info);
    return status;
}

/** Read every dataset of PointData or CellData (the group may be absent). */
static int read_array_group(hid_t root, const char *group_short, int is_point, const char *path,
                            fin_mesh *mesh)
{
    char group_name[64];
    snprintf(group_name, sizeof group_name, VTKHDF_ROOT "/%s", group_short);
    if (H5Lexists(root, group_short, H5P_DEFAULT) <= 0)
        return FIN_OK;
    hid_t group = H5Gopen2(root, group_short, H5P_DEFAULT);
    if (group < 0)
        return fin_error(FIN_ERR_FORMAT, "%s: %s is not a group", path, group_name);
    name_list list;
    int status = list_group(group, path, group_name, &list);
    for (size_t i = 0; status == FIN_OK && i < list.count; i++) {
        if (is_dataset(group, list.names[i]))
            status = read_array(group, list.names[i], is_point, path, group_name, mesh);
        else
            fin_verbose("%s: skipping %s/%s (not a dataset)", path, group_name, list.names[i]);
    }
    name_list_clear(&list);
    H5Gclose(group);
    return status;
}

/** Read FieldData/finesse_metadata (uint8 or int8 text, or a string) into mesh->metadata. */
static int read_metadata(hid_t group, const char *path, fin_mesh *mesh)
{
    int status = FIN_OK;
    const char *group_name = VTKHDF_ROOT "/FieldData";
    dataset_info info;
    char *text = NULL;
    FIN_TRY(dataset_open(group, METADATA_NAME, path, group_name, &info));
    if (info.type_class != H5T_INTEGER || info.type_size != 1 || info.rank != 1) {
        status = fin_error(FIN_ERR_FORMAT, "%s: dataset %s/" METADATA_NAME " must be a 1-D array of bytes",
                           path, group_name);
        goto cleanup;
    }
    FIN_TRY(dataset_read(&info, H5T_NATIVE_UCHAR, 1, path, group_name, METADATA_NAME, (void **)&text));
    json_error_t error;
    json_t *metadata = json_loadb(text, (size_t)info.dims[0], 0, &error);
    if (!metadata || !json_is_object(metadata)) {
        status = fin_error(FIN_ERR_FORMAT, "%s: dataset %s/" METADATA_NAME ": %s", path, group_name,
                           metadata ? "not a JSON object" : error.text);
        json_decref(metadata);
        goto cleanup;
    }
    json_decref(mesh->metadata);
    mesh->metadata = metadata;
cleanup:
    fin_free(text);
    dataset_close(&info);
    return status;
}

/** Read FieldData: metadata and sets; other field arrays are ignored. */
static int read_field_data(hid_t root, const char *path, fin_mesh *mesh)
{
    const char *group_name = VTKHDF_ROOT "/FieldData";
    if (H5Lexists(root, "FieldData", H5P_DEFAULT) <= 0)
        return FIN_OK;
    hid_t group = H5Gopen2(root, "FieldData", H5P_DEFAULT);
    if (group < 0)
        return fin_error(FIN_ERR_FORMAT, "%s: %s is not a group", path, group_name);
    name_list list;
    int status = list_group(group, path, group_name, &list);
    size_t node_prefix = strlen(NODESET_PREFIX), cell_prefix = strlen(CELLSET_PREFIX);
    for (size_t i = 0; status == FIN_OK && i < list.count; i++) {
        const char *name = list.names[i];
        if (!is_dataset(group, name))
            continue;
        int is_node = strncmp(name, NODESET_PREFIX, node_prefix) == 0 && name[node_prefix];
        int is_cell = strncmp(name, CELLSET_PREFIX, cell_prefix) == 0 && name[cell_prefix];
        if (strcmp(name, METADATA_NAME) == 0) {
            status = read_metadata(group, path, mesh);
        } else if (is_node || is_cell) {
            int64_t *ids = NULL;
            size_t count = 0;
            status = read_int64_dataset(group, name, path, group_name, -1, &ids, &count);
            size_t limit = is_node ? mesh->n_points : mesh->n_cells;
            for (size_t k = 0; status == FIN_OK && k < count; k++)
                if (ids[k] < 0 || (uint64_t)ids[k] >= (uint64_t)limit)
                    status = fin_error(FIN_ERR_FORMAT, "%s: dataset %s/%s: entry %zu: index %lld out of "
                                       "range [0, %zu)", path, group_name, name, k, (long long)ids[k], limit);
            if (status == FIN_OK)
                status = is_node ? fin_mesh_add_node_set(mesh, name + node_prefix, count, ids)
                                 : fin_mesh_add_cell_set(mesh, name + cell_prefix, count, ids);
            fin_free(ids);
        } else {
            fin_verbose("%s: ignoring field data %s/%s", path, group_name, name);
        }
    }
    name_list_clear(&list);
    H5Gclose(group);
    return status;
}

/** Negate x and y of the points and of every 3-component real array (RAS <-> LPS). */
static void flip_xy(fin_mesh *mesh)
{
    negate_xy(mesh->points, mesh->n_points);
    fin_array_list *lists[2] = {&mesh->point_data, &mesh->cell_data};
    for (int l = 0; l < 2; l++)
        for (size_t i = 0; i < lists[l]->count; i++) {
            fin_array *array = lists[l]->items[i];
            if (is_vector_array(array))
                negate_xy(array->reals, array->tuples);
        }
}

int fin_vtkhdf_read(const char *path, fin_mesh **out)
{
    int status = FIN_OK;
    fin_mesh *mesh = NULL;
    hid_t file = -1, root = -1;
    *out = NULL;
    hdf5_quiet();
    FILE *probe = fopen(path, "rb");
    if (!probe)
        return fin_error(FIN_ERR_IO, "%s: cannot open: %s", path, strerror(errno));
    fclose(probe);
    if (H5Fis_hdf5(path) <= 0)
        return fin_error(FIN_ERR_FORMAT, "%s: not an HDF5 file", path);
    file = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
    if (file < 0)
        return fin_error(FIN_ERR_FORMAT, "%s: HDF5 cannot open the file", path);
    if (H5Lexists(file, "VTKHDF", H5P_DEFAULT) <= 0 || (root = H5Gopen2(file, "VTKHDF", H5P_DEFAULT)) < 0) {
        status = fin_error(FIN_ERR_FORMAT, "%s: no " VTKHDF_ROOT " group: not a VTKHDF file", path);
        goto cleanup;
    }
    FIN_TRY(check_header(root, path));
    char space[16] = "LPS";
    if (H5Aexists(root, "finesse_space") > 0) {
        FIN_TRY(read_attribute_string(root, "finesse_space", space, sizeof space, path));
        if (strcmp(space, "LPS") != 0 && strcmp(space, "RAS") != 0) {
            status = fin_error(FIN_ERR_FORMAT, "%s: attribute " VTKHDF_ROOT "/finesse_space is \"%s\" "
                               "(expected LPS or RAS)", path, space);
            goto cleanup;
        }
    }
    size_t n_points = 0, n_cells = 0, n_connectivity = 0;
    FIN_TRY(read_count(root, "NumberOfPoints", path, &n_points));
    FIN_TRY(read_count(root, "NumberOfCells", path, &n_cells));
    FIN_TRY(read_count(root, "NumberOfConnectivityIds", path, &n_connectivity));
    FIN_TRY(fin_mesh_create(&mesh));
    FIN_TRY(read_points(root, n_points, path, mesh));
    FIN_TRY(read_cells(root, n_cells, n_connectivity, path, mesh));
    FIN_TRY(read_array_group(root, "PointData", 1, path, mesh));
    FIN_TRY(read_array_group(root, "CellData", 0, path, mesh));
    FIN_TRY(read_field_data(root, path, mesh));
    if (strcmp(space, "RAS") == 0)
        flip_xy(mesh);
    FIN_TRY(fin_mesh_set_metadata(mesh, "input_space", json_string(space)));
    FIN_TRY(fin_mesh_validate(mesh, path));
    *out = mesh;
    mesh = NULL;
cleanup:
    if (root >= 0)
        H5Gclose(root);
    if (file >= 0)
        H5Fclose(file);
    fin_mesh_destroy(&mesh);
    return status;
}
