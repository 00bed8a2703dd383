/* stage_options.h: the command-line options finesse-forward and
 * finesse-enforce share (-c, -o, --annulus, --free-edge, --set), on top of
 * core/cli.h.
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#ifndef FIN_STAGE_OPTIONS_H
#define FIN_STAGE_OPTIONS_H

#include "cli.h"

#define FIN_STAGE_MAX_SETS 64

typedef struct fin_stage_options {
    const char *config_path;   /* -c, --config: the case file (NULL: defaults) */
    const char *output_path;   /* -o, --output: the result */
    const char *annulus_path;  /* --annulus: prescribed annulus displacement */
    const char *free_edge_path; /* --free-edge: prescribed free-edge displacement */
    const char *sets[FIN_STAGE_MAX_SETS]; /* --set section.key=value, in order */
    int n_sets;
} fin_stage_options;

/**
 * Handle @p arg if it is one of the shared options (taking its value);
 * returns 1 when it was, else 0.  Problems are reported through @p cli.
 */
int fin_stage_option(fin_cli *cli, const char *arg, fin_stage_options *options);

/** Report a missing -o (naming @p example, e.g. "forward.vtkhdf") through @p cli. */
void fin_stage_require_output(fin_cli *cli, const fin_stage_options *options, const char *example);

#endif /* FIN_STAGE_OPTIONS_H */
