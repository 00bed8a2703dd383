/* settings.c: finesse-settings, the case settings tool.
 *
 *   finesse-settings table
 *       print the Markdown table of every setting (section, key, unit, default,
 *       meaning), generated from core/config_schema.c: the README's table.
 *   finesse-settings check CASE.ini [--set section.key=value ...] [--changed]
 *       read and check a case file, apply the overrides, and print the resolved
 *       settings in internal units (mm, N, MPa, s, t/mm^3, rad) as INI text that
 *       reads back to the same values; the first error ends it with exit 1.
 *   finesse-settings defaults
 *       print every default in internal units (the same INI form).
 *   finesse-settings json CASE.ini [--set ...]
 *       the resolved settings as the JSON object stages record in metadata.
 *
 * Exit status: 0 ok, 1 the file or an override is wrong, 2 bad usage.
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "config.h"
#include "log.h"

static void usage(FILE *stream)
{
    fputs("usage: finesse-settings table\n"
          "       finesse-settings defaults\n"
          "       finesse-settings check CASE.ini [--set section.key=value ...] [--changed]\n"
          "       finesse-settings json CASE.ini [--set section.key=value ...]\n"
          "\n"
          "  table     print the Markdown table of every setting (the README's table)\n"
          "  defaults  print every default, in internal units, as an INI file\n"
          "  check     read and check CASE.ini and print the resolved settings in\n"
          "            internal units (mm, N, MPa, s, t/mm^3, rad) as an INI file\n"
          "  json      the resolved settings as JSON (as stages record them)\n"
          "\n"
          "  --set s.k=v  override one setting (repeatable), checked like the file\n"
          "  --changed    print only the settings given in the file or by --set\n"
          "  -v, -q       more or less output;  -h, --help  this text\n",
          stream);
}

/** What the command line asks for. */
struct control {
    const char *command; /* table, defaults, check, json */
    const char *path;    /* CASE.ini */
    const char **sets;   /* --set values, in order */
    int n_sets;
    int changed_only;
};

/* Parse the command line; 0 ok, 2 bad usage (reported), -1 help printed. */
static int parse(int argc, char **argv, struct control *control)
{
    int bad = 0;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (strcmp(a, "-h") == 0 || strcmp(a, "--help") == 0) {
            usage(stdout);
            return -1;
        } else if (strcmp(a, "-v") == 0)
            fin_log_set_verbosity(FIN_VERBOSE);
        else if (strcmp(a, "-q") == 0)
            fin_log_set_verbosity(FIN_QUIET);
        else if (strcmp(a, "--changed") == 0)
            control->changed_only = 1;
        else if (strcmp(a, "--set") == 0 || strncmp(a, "--set=", 6) == 0) {
            const char *value = a[5] == '=' ? a + 6 : (i + 1 < argc ? argv[++i] : NULL);
            if (!value) {
                fin_error(FIN_ERR_USAGE, "--set needs section.key=value (see -h)");
                bad = 1;
                continue;
            }
            control->sets[control->n_sets++] = value;
        } else if (a[0] == '-' && a[1] != '\0') {
            fin_error(FIN_ERR_USAGE, "unknown option '%s' (see -h)", a);
            bad = 1;
        } else if (!control->command)
            control->command = a;
        else if (!control->path)
            control->path = a;
        else {
            fin_error(FIN_ERR_USAGE, "unexpected argument '%s' (see -h)", a);
            bad = 1;
        }
    }
    if (bad)
        return 2;
    const char *c = control->command;
    if (!c) {
        fin_error(FIN_ERR_USAGE, "missing command: table, defaults, check or json (see -h)");
        return 2;
    }
    int wants_file = strcmp(c, "check") == 0 || strcmp(c, "json") == 0;
    if (!wants_file && strcmp(c, "table") != 0 && strcmp(c, "defaults") != 0) {
        fin_error(FIN_ERR_USAGE, "unknown command '%s': use table, defaults, check or json (see -h)", c);
        return 2;
    }
    if (wants_file && !control->path) {
        fin_error(FIN_ERR_USAGE, "%s needs a case file (see -h)", c);
        return 2;
    }
    if (!wants_file && (control->path || control->n_sets)) {
        fin_error(FIN_ERR_USAGE, "%s takes no file and no --set (see -h)", c);
        return 2;
    }
    return 0;
}

int main(int argc, char **argv)
{
    int code = 0;
    fin_config *config = NULL;
    struct control control = {0};
    fin_log_init("finesse-settings");
    control.sets = fin_calloc((size_t)argc + 1, sizeof *control.sets);
    if (!control.sets) {
        fin_error(FIN_ERR_MEMORY, "out of memory");
        return 1;
    }
    int parsed = parse(argc, argv, &control);
    if (parsed != 0) {
        code = parsed < 0 ? 0 : 2;
        goto cleanup;
    }
    if (strcmp(control.command, "table") == 0) {
        fin_config_print_table(stdout);
        goto cleanup;
    }
    if (strcmp(control.command, "defaults") == 0) {
        if (fin_config_create_default(&config) != FIN_OK) {
            code = 1;
            goto cleanup;
        }
        fin_config_write(config, stdout, 0);
        goto cleanup;
    }
    if (fin_config_load(control.path, control.n_sets, control.sets, &config) != FIN_OK) {
        code = 1;
        goto cleanup;
    }
    if (strcmp(control.command, "json") == 0) {
        json_t *json = fin_config_to_json(config);
        char *text = json ? json_dumps(json, JSON_INDENT(2) | JSON_REAL_PRECISION(17)) : NULL;
        if (!text) {
            fin_error(FIN_ERR_MEMORY, "out of memory writing JSON");
            code = 1;
        } else
            printf("%s\n", text);
        free(text);
        json_decref(json);
        goto cleanup;
    }
    printf("# %s: resolved settings in internal units (mm, N, MPa, s, t/mm^3, rad)\n",
           control.path);
    fin_config_write(config, stdout, control.changed_only);
cleanup:
    fin_config_destroy(&config);
    fin_free(control.sets);
    if (fflush(stdout) != 0 && code == 0) {
        fin_error(FIN_ERR_IO, "cannot write the output");
        code = 1;
    }
    return code;
}
