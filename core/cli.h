/* cli.h: the command-line handling every stage shares.
 *
 * A stage keeps its own option table in its parse() (GMT style: one branch
 * per option, readable in place); this module does what every such table
 * repeats: walking argv, the standard options (-h/--help, -v/--verbose,
 * -q/--quiet), taking an option's value, --set collection, counting
 * positional arguments, and counting the problems so that parse() reports
 * every bad option before giving up.  The messages are the caller's where
 * stages word them differently; the shared ones are
 *     unknown option X (see PROGRAM -h)
 *     unexpected argument X: expected NAMES only
 *     expected NAMES (see PROGRAM -h)
 * A typical parse():
 *
 *     fin_cli cli;
 *     fin_cli_init(&cli, PROGRAM, argc, argv);
 *     for (const char *arg; (arg = fin_cli_next(&cli));) {
 *         if (fin_cli_standard(&cli, arg))
 *             continue;
 *         else if (strcmp(arg, "-o") == 0)
 *             fin_cli_value(&cli, &ctrl->output, ": expected a file name");
 *         else if (fin_cli_is_option(arg))
 *             fin_cli_unknown(&cli, arg);
 *         else
 *             fin_cli_positional(&cli, arg, 2, "IN and OUT");
 *     }
 *     return fin_cli_status(&cli);
 *
 * and main() returns fin_cli_exit_code(run(&ctrl)).
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#ifndef FIN_CLI_H
#define FIN_CLI_H

enum { FIN_CLI_MAX_POSITIONAL = 4 };

/** The state of one command-line walk. */
typedef struct fin_cli {
    const char *program; /**< the stage's name, for "see PROGRAM -h" */
    int argc;
    char **argv;
    int index;           /**< argv index of the argument in hand (0 before the first) */
    int errors;          /**< usage problems reported so far */
    int help;            /**< -h or --help seen */
    int verbosity;       /**< FIN_NORMAL, or FIN_VERBOSE / FIN_QUIET from -v / -q */
    int n_positional;    /**< positional arguments kept */
    const char *positional[FIN_CLI_MAX_POSITIONAL]; /**< in order of appearance */
} fin_cli;

/** Start walking @p argv (argv[0] is skipped); verbosity starts at FIN_NORMAL. */
void fin_cli_init(fin_cli *cli, const char *program, int argc, char **argv);

/** The next argument, or NULL when all have been taken. */
const char *fin_cli_next(fin_cli *cli);

/**
 * Handle @p arg if it is -h/--help, -v/--verbose or -q/--quiet (recorded in
 * cli->help, cli->verbosity); returns 1 when it was one of them, else 0.
 */
int fin_cli_standard(fin_cli *cli, const char *arg);

/**
 * The value of the option in hand: the next argument, which is consumed,
 * into @p *value; returns 1.  When there is none, @p *value is left as it
 * is, the option's name followed by @p missing is reported (e.g.
 * " needs a value": "-o needs a value") and counted, and 0 is returned.
 */
int fin_cli_value(fin_cli *cli, const char **value, const char *missing);

/**
 * Add @p value to the --set list @p sets of @p *count entries, at most
 * @p capacity; returns 0 when the list is full (the caller reports that in
 * its words with fin_cli_error), else 1.
 */
int fin_cli_add_set(const char **sets, int *count, int capacity, const char *value);

/** Report one usage problem (printf-style, as fin_error) and count it. */
void fin_cli_error(fin_cli *cli, const char *format, ...) __attribute__((format(printf, 2, 3)));

/** "unknown option ARG (see PROGRAM -h)", counted. */
void fin_cli_unknown(fin_cli *cli, const char *arg);

/** 1 when @p arg looks like an option: "-" followed by something ("-" alone is not). */
int fin_cli_is_option(const char *arg);

/**
 * Keep positional argument @p arg when fewer than @p max (at most
 * FIN_CLI_MAX_POSITIONAL) are kept, else report "unexpected argument ARG:
 * expected NAMES only" (@p names e.g. "IN and OUT").
 */
void fin_cli_positional(fin_cli *cli, const char *arg, int max, const char *names);

/**
 * After the walk: when fewer than @p count positional arguments were given,
 * report "expected WHAT (see PROGRAM -h)"; returns 1 when all are there.
 */
int fin_cli_require_positional(fin_cli *cli, int count, const char *what);

/** FIN_ERR_USAGE when any problem was reported, else FIN_OK. */
int fin_cli_status(const fin_cli *cli);

/** A stage's exit status for a run's status: 0 FIN_OK, 2 FIN_ERR_USAGE, else 1. */
int fin_cli_exit_code(int status);

#endif /* FIN_CLI_H */
