/* cli.c: the command-line handling every stage shares (see cli.h).
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#include "cli.h"

#include "log.h"

#include <stdarg.h>
#include <stdio.h>
#include <string.h>

void fin_cli_init(fin_cli *cli, const char *program, int argc, char **argv)
{
    memset(cli, 0, sizeof *cli);
    cli->program = program;
    cli->argc = argc;
    cli->argv = argv;
    cli->verbosity = FIN_NORMAL;
}

const char *fin_cli_next(fin_cli *cli)
{
    if (cli->index + 1 >= cli->argc)
        return NULL;
    return cli->argv[++cli->index];
}

int fin_cli_standard(fin_cli *cli, const char *arg)
{
    if (strcmp(arg, "-h") == 0 || strcmp(arg, "--help") == 0)
        cli->help = 1;
    else if (strcmp(arg, "-v") == 0 || strcmp(arg, "--verbose") == 0)
        cli->verbosity = FIN_VERBOSE;
    else if (strcmp(arg, "-q") == 0 || strcmp(arg, "--quiet") == 0)
        cli->verbosity = FIN_QUIET;
    else
        return 0;
    return 1;
}

int fin_cli_value(fin_cli *cli, const char **value, const char *missing)
{
    const char *option = cli->argv[cli->index];
    const char *next = fin_cli_next(cli);
    if (!next) {
        fin_cli_error(cli, "%s%s", option, missing);
        return 0;
    }
    *value = next;
    return 1;
}

int fin_cli_add_set(const char **sets, int *count, int capacity, const char *value)
{
    if (*count >= capacity)
        return 0;
    sets[(*count)++] = value;
    return 1;
}

void fin_cli_error(fin_cli *cli, const char *format, ...)
{
    char message[1024];
    va_list args;
    va_start(args, format);
    vsnprintf(message, sizeof message, format, args);
    va_end(args);
    fin_error(FIN_ERR_USAGE, "%s", message);
    cli->errors++;
}

void fin_cli_unknown(fin_cli *cli, const char *arg)
{
    fin_cli_error(cli, "unknown option %s (see %s -h)", arg, cli->program);
}

int fin_cli_is_option(const char *arg) { return arg[0] == '-' && arg[1] != '\0'; }

void fin_cli_positional(fin_cli *cli, const char *arg, int max, const char *names)
{
    if (max > FIN_CLI_MAX_POSITIONAL)
        max = FIN_CLI_MAX_POSITIONAL;
    if (cli->n_positional < max)
        cli->positional[cli->n_positional++] = arg;
    else
        fin_cli_error(cli, "unexpected argument %s: expected %s only", arg, names);
}

int fin_cli_require_positional(fin_cli *cli, int count, const char *what)
{
    if (cli->n_positional >= count)
        return 1;
    fin_cli_error(cli, "expected %s (see %s -h)", what, cli->program);
    return 0;
}

int fin_cli_status(const fin_cli *cli) { return cli->errors ? FIN_ERR_USAGE : FIN_OK; }

int fin_cli_exit_code(int status)
{
    return status == FIN_OK ? 0 : status == FIN_ERR_USAGE ? 2 : 1;
}
