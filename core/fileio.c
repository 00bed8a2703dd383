/* fileio.c: atomic output files and whole-file reads (see fileio.h).
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#include "fileio.h"

#include "log.h"

#include <ctype.h>
#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include <unistd.h>

static int atomic_make_temp(const char *path, fin_atomic_file *file)
{
    memset(file, 0, sizeof *file);
    size_t length = strlen(path);
    file->final_path = fin_strdup(path);
    file->temp_path = fin_malloc(length + 16);
    if (!file->final_path || !file->temp_path) {
        /* the temporary name was never made: abort must not unlink it */
        fin_free(file->temp_path);
        file->temp_path = NULL;
        fin_atomic_abort(file);
        return fin_error(FIN_ERR_MEMORY, "%s: out of memory", path);
    }
    snprintf(file->temp_path, length + 16, "%s.tmp-XXXXXX", path);
    int fd = mkstemp(file->temp_path);
    if (fd < 0) {
        int saved = errno;
        fin_free(file->temp_path);
        file->temp_path = NULL;
        fin_atomic_abort(file);
        return fin_error(FIN_ERR_IO, "%s: cannot create output file: %s", path, strerror(saved));
    }
    fchmod(fd, 0644);
    close(fd);
    return FIN_OK;
}

int fin_atomic_reserve(const char *path, fin_atomic_file *file)
{
    return atomic_make_temp(path, file);
}

int fin_atomic_open(const char *path, fin_atomic_file *file)
{
    FIN_CALL(atomic_make_temp(path, file));
    file->stream = fopen(file->temp_path, "wb");
    if (!file->stream) {
        int saved = errno;
        fin_atomic_abort(file);
        return fin_error(FIN_ERR_IO, "%s: cannot write: %s", path, strerror(saved));
    }
    return FIN_OK;
}

int fin_atomic_commit(fin_atomic_file *file)
{
    int failed = 0;
    int saved = 0;
    if (file->stream) {
        if (fflush(file->stream) != 0 || ferror(file->stream)) {
            failed = 1;
            saved = errno;
        }
        if (fclose(file->stream) != 0 && !failed) {
            failed = 1;
            saved = errno;
        }
        file->stream = NULL;
    }
    if (!failed && rename(file->temp_path, file->final_path) != 0) {
        failed = 1;
        saved = errno;
    }
    if (failed) {
        int status = fin_error(FIN_ERR_IO, "%s: write failed: %s", file->final_path,
                               strerror(saved));
        fin_atomic_abort(file);
        return status;
    }
    fin_free(file->temp_path);
    fin_free(file->final_path);
    file->temp_path = NULL;
    file->final_path = NULL;
    return FIN_OK;
}

void fin_atomic_abort(fin_atomic_file *file)
{
    if (!file)
        return;
    if (file->stream) {
        fclose(file->stream);
        file->stream = NULL;
    }
    if (file->temp_path) {
        unlink(file->temp_path);
        fin_free(file->temp_path);
        file->temp_path = NULL;
    }
    fin_free(file->final_path);
    file->final_path = NULL;
}

int fin_file_read_all(const char *path, char **data, size_t *size)
{
    *data = NULL;
    if (size)
        *size = 0;
    FILE *stream = fopen(path, "rb");
    if (!stream)
        return fin_error(FIN_ERR_IO, "%s: cannot open: %s", path, strerror(errno));
    struct stat info;
    if (fstat(fileno(stream), &info) != 0 || !S_ISREG(info.st_mode)) {
        fclose(stream);
        return fin_error(FIN_ERR_IO, "%s: not a regular file", path);
    }
    size_t length = (size_t)info.st_size;
    char *buffer = fin_malloc(length + 1);
    if (!buffer) {
        fclose(stream);
        return fin_error(FIN_ERR_MEMORY, "%s: out of memory reading %zu bytes", path, length);
    }
    size_t got = fread(buffer, 1, length, stream);
    int read_error = ferror(stream);
    fclose(stream);
    if (got != length || read_error) {
        fin_free(buffer);
        return fin_error(FIN_ERR_IO, "%s: read failed", path);
    }
    buffer[length] = '\0';
    *data = buffer;
    if (size)
        *size = length;
    return FIN_OK;
}

const char *fin_path_extension(const char *path)
{
    static char extension[32];
    const char *slash = strrchr(path, '/');
    const char *base = slash ? slash + 1 : path;
    const char *dot = strrchr(base, '.');
    if (!dot || dot == base)
        return "";
    /* two-part extensions */
    if (strcasecmp(dot, ".json") == 0 && dot - base >= 4 && strncasecmp(dot - 4, ".mrk", 4) == 0)
        dot -= 4;
    size_t n = strlen(dot);
    if (n >= sizeof extension)
        return "";
    for (size_t i = 0; i <= n; i++)
        extension[i] = (char)tolower((unsigned char)dot[i]);
    return extension;
}
