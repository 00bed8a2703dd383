/* stage_options.c: options shared by the solver stages (see stage_options.h).
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#include "stage_options.h"

#include <string.h>

int fin_stage_option(fin_cli *cli, const char *arg, fin_stage_options *o)
{
    if (!strcmp(arg, "-c") || !strcmp(arg, "--config"))
        fin_cli_value(cli, &o->config_path, " needs a file name");
    else if (!strcmp(arg, "-o") || !strcmp(arg, "--output"))
        fin_cli_value(cli, &o->output_path, " needs a file name");
    else if (!strcmp(arg, "--annulus"))
        fin_cli_value(cli, &o->annulus_path, " needs a file name");
    else if (!strcmp(arg, "--free-edge"))
        fin_cli_value(cli, &o->free_edge_path, " needs a file name");
    else if (!strcmp(arg, "--set")) {
        const char *value = NULL;
        if (fin_cli_value(cli, &value, " needs section.key=value") &&
            !fin_cli_add_set(o->sets, &o->n_sets, FIN_STAGE_MAX_SETS, value))
            fin_cli_error(cli, "more than %d --set options", FIN_STAGE_MAX_SETS);
    } else
        return 0;
    return 1;
}

void fin_stage_require_output(fin_cli *cli, const fin_stage_options *o, const char *example)
{
    if (!o->output_path)
        fin_cli_error(cli, "no output given (-o %s)", example);
}
