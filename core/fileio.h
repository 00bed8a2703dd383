/* fileio.h: atomic output files.
 *
 * Every output is written to a temporary name in the same folder
 * ("<name>.tmp-XXXXXX") and renamed onto the final name only when complete,
 * so a failed or interrupted stage never leaves a partial file.  Libraries
 * that open files by name (HDF5, libpng through FILE*) use the temporary name.
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#ifndef FIN_FILEIO_H
#define FIN_FILEIO_H

#include <stdio.h>

typedef struct fin_atomic_file {
    char *final_path;
    char *temp_path;
    FILE *stream;  /**< open for writing ("wb") unless created with fin_atomic_reserve */
} fin_atomic_file;

/** Create the temporary file next to @p path and open it for writing. */
int fin_atomic_open(const char *path, fin_atomic_file *file);
/**
 * Create the temporary name only (the file exists, empty, closed): for
 * libraries that open by name.  Write to file->temp_path, then commit.
 */
int fin_atomic_reserve(const char *path, fin_atomic_file *file);
/** Flush, close and rename onto the final path; on any failure the temporary is removed. */
int fin_atomic_commit(fin_atomic_file *file);
/** Close and remove the temporary; safe on a zeroed or already finished struct. */
void fin_atomic_abort(fin_atomic_file *file);

/** Read a whole file into a NUL-terminated buffer (fin_free it). */
int fin_file_read_all(const char *path, char **data, size_t *size);
/** Lower-case extension of @p path including multi-part ones (".mrk.json", ".vtkhdf"); "" if none. */
const char *fin_path_extension(const char *path);

#endif /* FIN_FILEIO_H */
