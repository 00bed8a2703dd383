/* inputs.h: what the meshing stages share when reading their inputs: file
 * lists from a case config, curves from Slicer markups with their checks, and
 * commissure points assigned to the curves they lie on.
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#ifndef FIN_MESHING_INPUTS_H
#define FIN_MESHING_INPUTS_H

#include "config.h"
#include "curve.h"

#include <stddef.h>

enum { FIN_MAX_FILES = 8 };

/** A list of file names (owned). */
typedef struct fin_file_list {
    size_t count;
    char *names[FIN_MAX_FILES];
} fin_file_list;

void fin_file_list_clear(fin_file_list *list);
/** Append a copy of @p name; error beyond FIN_MAX_FILES. */
int fin_file_list_add(fin_file_list *list, const char *name);
/**
 * The comma-separated file names of a STRING key, each resolved against the
 * folder of the config file (as fin_config_file does for one name); appended to @p list.
 */
int fin_config_file_list(const fin_config *config, const char *section, const char *key,
                         fin_file_list *list);

/**
 * Read the first markup of @p path as a curve.  @p need_closed: 1 closed
 * required, 0 open required, -1 either.  Checks: at least 3 points, no
 * coinciding neighbours, no self-crossing.  @p closed_out (may be NULL) tells which.
 * @param what  "annulus", "free edge", ... for messages
 */
int fin_curve_read(const char *path, int need_closed, const char *what, fin_curve **out,
                   int *closed_out);
/**
 * The same with the self-crossing check only when @p check_simple: a closed
 * valve's systolic free edge folds onto itself where the leaflets meet, and only
 * curves that nodes are projected onto need to be simple.
 */
int fin_curve_read_checked(const char *path, int need_closed, int check_simple, const char *what,
                           fin_curve **out, int *closed_out);

/** Commissure points read from point-list files. */
typedef struct fin_point_pool {
    size_t count;
    double *points;  /**< 3*count, mm */
    char **labels;   /**< count labels ("" if none) */
    char **sources;  /**< count file names (not owned: point into the caller's list) */
} fin_point_pool;

/** Append every point of every file (any markup type) to @p pool. */
int fin_point_pool_read(const fin_file_list *files, fin_point_pool *pool);
void fin_point_pool_clear(fin_point_pool *pool);

/**
 * Split the pool between the annulus and the free edge (NULL: all on the
 * annulus): each point goes to the nearer curve and must be within
 * @p tolerance of it.  Outputs (allocated, count each) hold arc lengths and
 * pointers to the labels.  The two counts must agree when a free edge is given.
 */
int fin_point_pool_assign(const fin_point_pool *pool, const fin_curve *annulus,
                          const fin_curve *free_edge, double tolerance, double **s_annulus,
                          const char ***labels_annulus, size_t *n_annulus, double **s_free,
                          const char ***labels_free, size_t *n_free);

/** Create the folder @p path if it does not exist (one level). */
int fin_make_folder(const char *path);

/** Seconds since an arbitrary start (monotonic clock). */
double fin_wall_seconds(void);

#endif /* FIN_MESHING_INPUTS_H */
