/* config.h: case settings (INI, read with inih), every dimensional value with its unit.
 *
 * The schema (config_schema.c) lists every section and key the program knows,
 * with type, dimension, default and meaning; it is the single source of the
 * README's settings table (finesse-convert --config-table prints it).
 * Reading a file:
 *   - values are converted to mm - N - MPa - s - tonne/mm^3 (units.h);
 *   - a missing or wrong-dimension unit, an unknown section or key (with the
 *     closest known key suggested), a bad number, a duplicated key, or a line
 *     longer than inih's 200-character limit is an error naming file and line;
 *   - keys not in the file take the schema default.
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#ifndef FIN_CONFIG_H
#define FIN_CONFIG_H

#include "units.h"

#include <jansson.h>
#include <stdio.h>

enum fin_key_type {
    FIN_KEY_REAL = 0,   /**< number with unit per its dimension */
    FIN_KEY_INT,        /**< integer, dimensionless */
    FIN_KEY_BOOL,       /**< true/false, yes/no, on/off, 1/0 */
    FIN_KEY_STRING,     /**< free text (file names, lists of tags) */
    FIN_KEY_CHOICE      /**< one of the words in .choices ("static|dynamic") */
};

/** One known key of the schema. */
typedef struct fin_config_key {
    const char *section;
    const char *key;
    enum fin_key_type type;
    enum fin_dimension dimension; /**< for FIN_KEY_REAL */
    const char *default_text;     /**< as it would be written in a file ("13.3 kPa"); NULL: no default */
    const char *choices;          /**< for FIN_KEY_CHOICE: "a|b|c" */
    const char *meaning;          /**< one line for the README */
} fin_config_key;

/** The schema: every known key, terminated by an entry with section == NULL. */
extern const fin_config_key fin_config_schema[];

typedef struct fin_config fin_config;

/** Settings with every default and no file. */
int fin_config_create_default(fin_config **out);
/** Read @p path over the defaults. */
int fin_config_read(const char *path, fin_config **out);
/** Override one value from text, as on a command line: "solver.max_iterations=30". */
int fin_config_set(fin_config *config, const char *assignment);
void fin_config_destroy(fin_config **config);

/* Accessors: the value in internal units (the default if not set).  Asking for
 * a key that is not in the schema, or with the wrong type, is a bug: it aborts
 * with a message naming the key. */
double fin_config_real(const fin_config *config, const char *section, const char *key);
long fin_config_int(const fin_config *config, const char *section, const char *key);
int fin_config_bool(const fin_config *config, const char *section, const char *key);
/** String or choice value ("" if unset with no default). */
const char *fin_config_string(const fin_config *config, const char *section, const char *key);
/** 1 if the value was given in the file or by fin_config_set, 0 if it is the default. */
int fin_config_is_set(const fin_config *config, const char *section, const char *key);
/** The file the settings came from ("" for defaults only). */
const char *fin_config_path(const fin_config *config);

/** All settings as a JSON object {section: {key: value}} in internal units, for metadata. */
json_t *fin_config_to_json(const fin_config *config);
/** Print the Markdown table of the schema (section, key, unit, default, meaning). */
void fin_config_print_table(FILE *stream);

#endif /* FIN_CONFIG_H */
