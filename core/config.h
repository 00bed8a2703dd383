/* config.h: case settings (INI, read with inih), every dimensional value with its unit.
 *
 * The schema (config_schema.c) lists every section and key the program knows,
 * with type, dimension, default and meaning; it is the single source of the
 * README's settings table (finesse-settings table prints it).
 * Reading a file:
 *   - values are converted to mm - N - MPa - s - tonne/mm^3 (units.h);
 *   - a missing or wrong-dimension unit, an unknown section or key (with the
 *     closest known key suggested), a bad number, a value outside the key's
 *     range, a word not among its choices, a duplicated key, or a line
 *     longer than inih's 200-character limit is an error naming file and line;
 *   - comments start with ';' or '#' at the start of a line or after a blank;
 *   - keys not in the file take the schema default.
 * The first error ends the reading; it is reported once (fin_error) and the
 * function returns its status (FIN_ERR_INPUT, FIN_ERR_FORMAT, FIN_ERR_IO,
 * FIN_ERR_MEMORY); fin_config_set returns FIN_ERR_USAGE for a bad override.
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
    FIN_KEY_CHOICE,     /**< one of the words in .choices ("static|dynamic") */
    FIN_KEY_CHOICE_LIST, /**< comma-separated words of .choices, each at most once; "" = none */
    FIN_KEY_REAL_LIST   /**< comma-separated numbers, each with its unit ("0.1 mm, 0.2 mm"); "" = none */
};

/** One known key of the schema. */
typedef struct fin_config_key {
    const char *section;
    const char *key;
    enum fin_key_type type;
    enum fin_dimension dimension; /**< for FIN_KEY_REAL and FIN_KEY_REAL_LIST */
    const char *default_text;     /**< as it would be written in a file ("13.3 kPa"); NULL: no default */
    const char *choices;          /**< for FIN_KEY_CHOICE and FIN_KEY_CHOICE_LIST: "a|b|c" */
    const char *meaning;          /**< one line for the README */
    const char *range;            /**< allowed interval in internal units for REAL, INT and
                                       REAL_LIST: "(0,inf)", "[0,1]", "[1,inf)"; NULL: any */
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
/**
 * Checks that involve several keys (dt_min <= dt_initial <= dt_max, stretch_slack <
 * stretch_taut, ...): FIN_ERR_INPUT with a message naming the keys and the file.
 */
int fin_config_check(const fin_config *config);
/**
 * What a stage does with its command line: read @p path (NULL: defaults only), apply
 * the @p n_sets overrides "section.key=value" in order, then fin_config_check.
 * On failure *out is NULL.
 */
int fin_config_load(const char *path, int n_sets, const char *const *sets, fin_config **out);
void fin_config_destroy(fin_config **config);

/* Accessors: the value in internal units (the default if not set).  Asking for
 * a key that is not in the schema, or with the wrong type, is a bug: it aborts
 * with a message naming the key. */
double fin_config_real(const fin_config *config, const char *section, const char *key);
long fin_config_int(const fin_config *config, const char *section, const char *key);
int fin_config_bool(const fin_config *config, const char *section, const char *key);
/** Text of a STRING or CHOICE value ("" if unset with no default); for CHOICE_LIST the
 *  normalized words ("commissure,coaptation"), for REAL_LIST the text as given. */
const char *fin_config_string(const fin_config *config, const char *section, const char *key);
/** 1 if the value was given in the file or by fin_config_set, 0 if it is the default. */
int fin_config_is_set(const fin_config *config, const char *section, const char *key);
/** The file the settings came from ("" for defaults only). */
const char *fin_config_path(const fin_config *config);

/** Values of a FIN_KEY_REAL_LIST key in internal units; *count gets their number (0: empty). */
const double *fin_config_real_list(const fin_config *config, const char *section, const char *key,
                                   size_t *count);
/** 1 if @p word is the value of a CHOICE key or one of the words of a CHOICE_LIST key. */
int fin_config_has_word(const fin_config *config, const char *section, const char *key,
                        const char *word);
/**
 * A file-name setting resolved against the folder of the settings file (names in a
 * case.ini are relative to the case folder; absolute names stay).  *path is a new
 * string (fin_free it), or NULL if the value is empty.
 */
int fin_config_file(const fin_config *config, const char *section, const char *key, char **path);
/** The schema entry of a key, or NULL if there is none. */
const fin_config_key *fin_config_find_key(const char *section, const char *key);

/** All settings as a JSON object {section: {key: value}} in internal units, for metadata. */
json_t *fin_config_to_json(const fin_config *config);
/**
 * Settings from an object made by fin_config_to_json (for example a previous stage's
 * metadata): the keys present are set, the others keep their defaults.  Unknown keys
 * and values of the wrong JSON type are errors naming the key.
 */
int fin_config_from_json(const json_t *object, fin_config **out);
/**
 * Write every setting as INI text in internal units ("pressure = 0.0133 MPa"), a file
 * that fin_config_read reads back to the same values; set_only = 1 writes only the
 * keys given in the file or by fin_config_set.
 */
void fin_config_write(const fin_config *config, FILE *stream, int set_only);
/** Print the Markdown table of the schema (section, key, unit, default, meaning). */
void fin_config_print_table(FILE *stream);

#endif /* FIN_CONFIG_H */
