/* config.c: case settings from INI files (inih), checked against the schema.
 *
 * Reading a file:
 *   1. The whole file is read into memory and scanned: a NUL byte, or a line
 *      longer than inih can hold (Debian builds inih with INI_MAX_LINE 200 and
 *      INI_USE_STACK, so fgets-style reads of 199 characters cut longer lines
 *      silently), is an error naming the line.
 *   2. inih parses it through ini_parse_stream with our own line reader.  The
 *      reader counts lines (Debian's inih is built without
 *      INI_HANDLER_LINENO, so the handler is not told the line), removes a
 *      UTF-8 byte-order mark, leading blanks (so that inih's multi-line
 *      continuation never joins two lines), comments (';' or '#' at the start
 *      of a line, or after a blank anywhere in it: we strip both ourselves,
 *      whatever INI_ALLOW_INLINE_COMMENTS and INI_INLINE_COMMENT_PREFIXES the
 *      library was built with) and trailing blanks, and checks section headers
 *      (inih calls the handler only for keys, so an unknown empty section
 *      would otherwise pass).
 *   3. The handler looks the key up in the schema, refuses duplicates and
 *      converts the value (units.h for reals).  The first error stops the
 *      reader; it names file, line, section and key, and for an unknown name
 *      suggests the closest known one (Levenshtein distance, Wagner & Fischer
 *      1974; a name that is a prefix of a known one counts as distance 1).
 *
 * Values live in one slot per schema entry, so accessors are a lookup.
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#include "config.h"

#include <ctype.h>
#include <errno.h>
#include <ini.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "fileio.h"
#include "log.h"

/* Longest line (without its end) that Debian's inih reads whole: fgets into a
 * buffer of INI_MAX_LINE (200) bytes keeps 199 characters. */
#define LINE_LIMIT 199

/** One setting's value. */
struct value {
    double real;      /* internal units */
    long integer;
    int boolean;
    char *text;       /* STRING, CHOICE, CHOICE_LIST (normalized "a,b") and REAL_LIST as given */
    double *list;     /* REAL_LIST values, internal units */
    size_t list_size;
    int is_set;       /* given in the file or by fin_config_set */
    int line;         /* line in the file (0: default or set from the command line) */
};

struct fin_config {
    char *path; /* "" for defaults only */
    size_t n_keys;
    struct value *values;
};

/* --- schema lookup ----------------------------------------------------- */

static size_t schema_size(void)
{
    size_t n = 0;
    while (fin_config_schema[n].section)
        n++;
    return n;
}

static long find_index(const char *section, const char *key)
{
    for (size_t i = 0; fin_config_schema[i].section; i++)
        if (strcmp(fin_config_schema[i].section, section) == 0 &&
            strcmp(fin_config_schema[i].key, key) == 0)
            return (long)i;
    return -1;
}

const fin_config_key *fin_config_find_key(const char *section, const char *key)
{
    long i = find_index(section, key);
    return i < 0 ? NULL : &fin_config_schema[i];
}

static int section_known(const char *section)
{
    for (size_t i = 0; fin_config_schema[i].section; i++)
        if (strcmp(fin_config_schema[i].section, section) == 0)
            return 1;
    return 0;
}

/* Edit distance, case-insensitive, on the first 63 characters; 1 for a proper prefix. */
static int distance(const char *a, const char *b)
{
    int row[64];
    size_t la = strlen(a), lb = strlen(b);
    if (la > 63)
        la = 63;
    if (lb > 63)
        lb = 63;
    if (la > 0 && lb > 0 && (strncasecmp(a, b, la < lb ? la : lb) == 0) && la != lb)
        return 1;
    for (size_t j = 0; j <= lb; j++)
        row[j] = (int)j;
    for (size_t i = 1; i <= la; i++) {
        int diagonal = row[0];
        row[0] = (int)i;
        for (size_t j = 1; j <= lb; j++) {
            int up = row[j];
            int cost = tolower((unsigned char)a[i - 1]) != tolower((unsigned char)b[j - 1]);
            int best = diagonal + cost;
            if (row[j - 1] + 1 < best)
                best = row[j - 1] + 1;
            if (up + 1 < best)
                best = up + 1;
            row[j] = best;
            diagonal = up;
        }
    }
    return row[lb];
}

/* The known section closest to @p section. */
static const char *closest_section(const char *section)
{
    const char *best = NULL;
    int best_distance = INT_MAX;
    for (size_t i = 0; fin_config_schema[i].section; i++) {
        int d = distance(section, fin_config_schema[i].section);
        if (d < best_distance) {
            best_distance = d;
            best = fin_config_schema[i].section;
        }
    }
    return best;
}

/* The known key closest to [section] key: the same key in another section if
 * there is one, else the closest key of the section (or of any section). */
static const fin_config_key *closest_key(const char *section, const char *key)
{
    const fin_config_key *best = NULL;
    int best_distance = INT_MAX;
    for (size_t i = 0; fin_config_schema[i].section; i++) {
        const fin_config_key *k = &fin_config_schema[i];
        int d = distance(key, k->key) * 4;
        if (strcmp(k->section, section) != 0)
            d += strcasecmp(k->key, key) == 0 ? 1 : 3; /* other sections: a small penalty */
        if (d < best_distance) {
            best_distance = d;
            best = k;
        }
    }
    return best ? best : &fin_config_schema[0]; /* the schema is never empty */
}

#define TYPE(t) (1u << (t))

/* Abort on a programming error: a key that is not in the schema or of another type. */
static const fin_config_key *schema_entry(const char *section, const char *key, long *index,
                                          const char *what, unsigned types)
{
    long i = find_index(section, key);
    if (i < 0) {
        fprintf(stderr,
                "finesse: internal error: %s: setting [%s] %s is not in the schema "
                "(core/config_schema.c)\n",
                what, section, key);
        fflush(stderr);
        abort();
    }
    const fin_config_key *k = &fin_config_schema[i];
    if (!(types & (1u << k->type))) {
        fprintf(stderr, "finesse: internal error: %s: setting [%s] %s has another type\n", what,
                section, key);
        fflush(stderr);
        abort();
    }
    *index = i;
    return k;
}

/* --- value conversion -------------------------------------------------- */

/* Shortest %g form that reads back to the same double. */
static void format_real(char *out, size_t size, double x)
{
    for (int digits = 6; digits <= 17; digits++) {
        snprintf(out, size, "%.*g", digits, x);
        if (strtod(out, NULL) == x)
            return;
    }
}

static void value_clear(struct value *v)
{
    fin_free(v->text);
    fin_free(v->list);
    v->text = NULL;
    v->list = NULL;
    v->list_size = 0;
}

static char *trim(char *s)
{
    while (isspace((unsigned char)*s))
        s++;
    size_t n = strlen(s);
    while (n > 0 && isspace((unsigned char)s[n - 1]))
        s[--n] = '\0';
    return s;
}

/* Check @p x against an interval "(0,inf)", "[0,1]", ... of the schema. */
static int in_range(const char *range, double x, char *why, size_t why_size)
{
    if (!range)
        return 1;
    char open = range[0], close = range[strlen(range) - 1];
    char *end = NULL;
    double low = strtod(range + 1, &end);
    double high = strtod(end + 1, NULL);
    if (!(open == '(' ? x > low : x >= low) || !(close == ')' ? x < high : x <= high)) {
        snprintf(why, why_size, "must be in %s", range);
        return 0;
    }
    return 1;
}

/* One word of a "a|b|c" list matches @p word (length n). */
static int choice_allowed(const char *choices, const char *word, size_t n)
{
    const char *c = choices;
    while (*c) {
        size_t m = strcspn(c, "|");
        if (m == n && strncmp(c, word, n) == 0)
            return 1;
        c += m;
        if (*c == '|')
            c++;
    }
    return 0;
}

/* "one of a, b, c" (and a suggestion) for a bad choice word. */
static void choice_message(const char *choices, const char *word, size_t n, char *why,
                           size_t why_size)
{
    char list[256] = "", nearest[64] = "", candidate[64], given[64];
    int best = INT_MAX;
    snprintf(given, sizeof given, "%.*s", (int)(n < 63 ? n : 63), word);
    const char *c = choices;
    while (*c) {
        size_t m = strcspn(c, "|");
        snprintf(candidate, sizeof candidate, "%.*s", (int)(m < 63 ? m : 63), c);
        size_t used = strlen(list);
        snprintf(list + used, sizeof list - used, "%s%s", used ? ", " : "", candidate);
        int d = distance(given, candidate);
        if (d < best) {
            best = d;
            snprintf(nearest, sizeof nearest, "%s", candidate);
        }
        c += m;
        if (*c == '|')
            c++;
    }
    if (best <= 2 || best < (int)strlen(given) / 2)
        snprintf(why, why_size, "'%s' is not one of %s (did you mean %s?)", given, list, nearest);
    else
        snprintf(why, why_size, "'%s' is not one of %s", given, list);
}

/*
 * Convert @p text for key @p k into @p v (replacing what it held).  Returns
 * FIN_OK, FIN_ERR_INPUT with the reason in @p why, or FIN_ERR_MEMORY (reported).
 */
static int convert(const fin_config_key *k, const char *text, struct value *v, char *why,
                   size_t why_size)
{
    int status = FIN_OK;
    char *copy = fin_strdup(text), *normal = NULL;
    double *list = NULL;
    if (!copy)
        return fin_error(FIN_ERR_MEMORY, "out of memory reading a setting");
    char *t = trim(copy);
    switch (k->type) {
    case FIN_KEY_REAL: {
        double x = 0;
        if (fin_units_parse(t, k->dimension, &x, why, why_size) != FIN_OK ||
            !in_range(k->range, x, why, why_size)) {
            status = FIN_ERR_INPUT;
            break;
        }
        v->real = x;
        break;
    }
    case FIN_KEY_INT: {
        char *end = NULL;
        errno = 0;
        long x = strtol(t, &end, 10);
        if (*t == '\0' || *end != '\0' || end == t) {
            snprintf(why, why_size, "'%s' is not an integer", t);
            status = FIN_ERR_INPUT;
            break;
        }
        if (errno == ERANGE) {
            snprintf(why, why_size, "'%s' is out of range", t);
            status = FIN_ERR_INPUT;
            break;
        }
        if (!in_range(k->range, (double)x, why, why_size)) {
            status = FIN_ERR_INPUT;
            break;
        }
        v->integer = x;
        break;
    }
    case FIN_KEY_BOOL: {
        static const char *const yes[] = {"true", "yes", "on", "1"};
        static const char *const no[] = {"false", "no", "off", "0"};
        int found = -1;
        for (int i = 0; i < 4; i++) {
            if (strcasecmp(t, yes[i]) == 0)
                found = 1;
            if (strcasecmp(t, no[i]) == 0)
                found = 0;
        }
        if (found < 0) {
            snprintf(why, why_size, "'%s' is not a yes/no value: use true/false, yes/no, on/off or 1/0",
                     t);
            status = FIN_ERR_INPUT;
            break;
        }
        v->boolean = found;
        break;
    }
    case FIN_KEY_STRING:
    case FIN_KEY_CHOICE:
        if (k->type == FIN_KEY_CHOICE && !choice_allowed(k->choices, t, strlen(t))) {
            choice_message(k->choices, t, strlen(t), why, why_size);
            status = FIN_ERR_INPUT;
            break;
        }
        normal = fin_strdup(t);
        if (!normal) {
            status = fin_error(FIN_ERR_MEMORY, "out of memory reading a setting");
            break;
        }
        fin_free(v->text);
        v->text = normal;
        normal = NULL;
        break;
    case FIN_KEY_CHOICE_LIST:
    case FIN_KEY_REAL_LIST: {
        size_t n = 0, used = 0, items = *t ? 1 : 0;
        for (const char *c = t; *c; c++)
            items += *c == ',';
        normal = fin_malloc(strlen(t) + 1);
        if (k->type == FIN_KEY_REAL_LIST && items > 0)
            list = fin_calloc(items, sizeof *list);
        if (!normal || (items > 0 && k->type == FIN_KEY_REAL_LIST && !list)) {
            status = fin_error(FIN_ERR_MEMORY, "out of memory reading a setting");
            break;
        }
        normal[0] = '\0';
        char *item = t;
        while (items > 0) {
            char *comma = strchr(item, ',');
            if (comma)
                *comma = '\0';
            char *word = trim(item);
            if (*word == '\0') {
                snprintf(why, why_size, "empty item in the list '%s'", text);
                status = FIN_ERR_INPUT;
                break;
            }
            if (k->type == FIN_KEY_REAL_LIST) {
                char inner[200];
                if (fin_units_parse(word, k->dimension, &list[n], inner, sizeof inner) != FIN_OK ||
                    !in_range(k->range, list[n], inner, sizeof inner)) {
                    snprintf(why, why_size, "item %zu ('%s'): %s", n + 1, word, inner);
                    status = FIN_ERR_INPUT;
                    break;
                }
            } else {
                size_t wl = strlen(word);
                if (!choice_allowed(k->choices, word, wl)) {
                    choice_message(k->choices, word, wl, why, why_size);
                    status = FIN_ERR_INPUT;
                    break;
                }
                /* each word once */
                for (const char *p = normal; *p;) {
                    size_t m = strcspn(p, ",");
                    if (m == wl && strncmp(p, word, wl) == 0) {
                        snprintf(why, why_size, "'%s' is listed twice", word);
                        status = FIN_ERR_INPUT;
                        break;
                    }
                    p += m + (p[m] == ',');
                }
                if (status != FIN_OK)
                    break;
            }
            used += (size_t)sprintf(normal + used, "%s%s", used ? "," : "", word);
            n++;
            if (!comma)
                break;
            item = comma + 1;
        }
        if (status != FIN_OK)
            break;
        if (k->type == FIN_KEY_REAL_LIST) {
            /* keep the text as given (trimmed), the numbers in internal units */
            fin_free(v->list);
            v->list = list;
            v->list_size = n;
            list = NULL;
        }
        fin_free(v->text);
        v->text = normal;
        normal = NULL;
        break;
    }
    default:
        status = fin_error(FIN_ERR_INTERNAL, "setting [%s] %s: unknown type %d", k->section,
                           k->key, (int)k->type);
    }
    fin_free(normal);
    fin_free(list);
    fin_free(copy);
    return status;
}

/* --- create and destroy ------------------------------------------------ */

static int config_new(const char *path, fin_config **out)
{
    int status = FIN_OK;
    char why[256];
    fin_config *config = fin_calloc(1, sizeof *config);
    *out = NULL;
    if (!config)
        return fin_error(FIN_ERR_MEMORY, "out of memory for the settings");
    config->n_keys = schema_size();
    config->path = fin_strdup(path);
    config->values = fin_calloc(config->n_keys ? config->n_keys : 1, sizeof *config->values);
    if (!config->path || !config->values) {
        status = fin_error(FIN_ERR_MEMORY, "out of memory for the settings");
        goto cleanup;
    }
    for (size_t i = 0; i < config->n_keys; i++) {
        const fin_config_key *k = &fin_config_schema[i];
        const char *text = k->default_text;
        if (!text) {
            if (k->type == FIN_KEY_STRING || k->type == FIN_KEY_CHOICE_LIST ||
                k->type == FIN_KEY_REAL_LIST)
                text = "";
            else {
                fprintf(stderr, "finesse: internal error: setting [%s] %s has no default\n",
                        k->section, k->key);
                fflush(stderr);
                abort();
            }
        }
        status = convert(k, text, &config->values[i], why, sizeof why);
        if (status == FIN_ERR_INPUT) {
            fprintf(stderr,
                    "finesse: internal error: default of [%s] %s (core/config_schema.c): %s\n",
                    k->section, k->key, why);
            fflush(stderr);
            abort();
        }
        if (status != FIN_OK)
            goto cleanup;
    }
    *out = config;
    return FIN_OK;
cleanup:
    fin_config_destroy(&config);
    return status;
}

int fin_config_create_default(fin_config **out)
{
    return config_new("", out);
}

void fin_config_destroy(fin_config **config)
{
    if (!config || !*config)
        return;
    fin_config *c = *config;
    if (c->values)
        for (size_t i = 0; i < c->n_keys; i++)
            value_clear(&c->values[i]);
    fin_free(c->values);
    fin_free(c->path);
    fin_free(c);
    *config = NULL;
}

/* --- reading a file ---------------------------------------------------- */

struct reader {
    fin_config *config;
    const char *path;
    const char *next;   /* next line in the buffer */
    const char *end;
    int line;           /* number of the line last handed to inih */
    int error_line;     /* first line with an error we found (0: none) */
    int status;
    char message[512];
};

static void reader_fail(struct reader *r, int status, const char *format, ...)
    __attribute__((format(printf, 3, 4)));

static void reader_fail(struct reader *r, int status, const char *format, ...)
{
    if (r->error_line)
        return;
    va_list args;
    va_start(args, format);
    vsnprintf(r->message, sizeof r->message, format, args);
    va_end(args);
    r->error_line = r->line;
    r->status = status;
}

/* Remove comments: ';' or '#' at the start or after a blank. */
static void strip_comment(char *s)
{
    for (char *c = s; *c; c++)
        if ((*c == ';' || *c == '#') && (c == s || *(c - 1) == ' ' || *(c - 1) == '\t')) {
            *c = '\0';
            return;
        }
}

/* ini_reader: hand inih the next line, cleaned. */
static char *read_line(char *buffer, int size, void *stream)
{
    struct reader *r = stream;
    if (r->error_line || r->next >= r->end)
        return NULL;
    const char *start = r->next, *stop = memchr(start, '\n', (size_t)(r->end - start));
    if (!stop)
        stop = r->end;
    r->next = stop < r->end ? stop + 1 : r->end;
    r->line++;
    size_t n = (size_t)(stop - start);
    if (n > 0 && start[n - 1] == '\r')
        n--;
    if (r->line == 1 && n >= 3 && memcmp(start, "\xef\xbb\xbf", 3) == 0) {
        start += 3;
        n -= 3;
    }
    if (size <= 0 || n >= (size_t)size) {
        /* only if the library's line buffer is smaller than the 200 we check for */
        r->error_line = r->line;
        r->status = FIN_ERR_FORMAT;
        snprintf(r->message, sizeof r->message,
                 "line is too long (%zu characters) for inih's %d-character line buffer", n, size);
        return NULL;
    }
    memcpy(buffer, start, n);
    buffer[n] = '\0';
    char *s = buffer;
    while (*s == ' ' || *s == '\t')
        s++;
    strip_comment(s);
    char *t = trim(s);
    if (t != buffer)
        memmove(buffer, t, strlen(t) + 1);
    if (buffer[0] == '[') {
        char *close = strchr(buffer, ']');
        if (close) {
            char rest[LINE_LIMIT + 1];
            snprintf(rest, sizeof rest, "%s", close + 1);
            char *after = trim(rest);
            *close = '\0';
            char name[LINE_LIMIT + 1];
            snprintf(name, sizeof name, "%s", buffer + 1);
            char *section = trim(name);
            *close = ']';
            if (*after)
                reader_fail(r, FIN_ERR_FORMAT, "text '%s' after the section header [%s]", after,
                            section);
            else if (!section_known(section))
                reader_fail(r, FIN_ERR_INPUT, "unknown section [%s]; did you mean [%s]?", section,
                            closest_section(section));
        }
    }
    return buffer;
}

/* ini_handler: one key = value. */
static int handle_key(void *user, const char *section, const char *name, const char *value)
{
    struct reader *r = user;
    char why[400];
    if (r->error_line)
        return 1;
    if (section[0] == '\0') {
        reader_fail(r, FIN_ERR_FORMAT, "key '%s' before any [section]", name);
        return 1;
    }
    if (name[0] == '\0') {
        reader_fail(r, FIN_ERR_FORMAT, "[%s]: missing key name before '='", section);
        return 1;
    }
    long i = find_index(section, name);
    if (i < 0) {
        const fin_config_key *near = closest_key(section, name);
        reader_fail(r, FIN_ERR_INPUT, "unknown key '%s' in [%s]; did you mean [%s] %s?", name,
                    section, near->section, near->key);
        return 1;
    }
    struct value *v = &r->config->values[i];
    if (v->line > 0) {
        reader_fail(r, FIN_ERR_INPUT, "[%s] %s is given twice (first on line %d)", section, name,
                    v->line);
        return 1;
    }
    int status = convert(&fin_config_schema[i], value, v, why, sizeof why);
    if (status == FIN_ERR_MEMORY || status == FIN_ERR_INTERNAL) {
        r->status = status;
        r->error_line = r->line;
        r->message[0] = '\0'; /* already reported */
        return 1;
    }
    if (status != FIN_OK) {
        reader_fail(r, status, "[%s] %s = %s: %s", section, name, value, why);
        return 1;
    }
    v->is_set = 1;
    v->line = r->line;
    return 1;
}

/* Copy line @p number (1-based) of @p data into @p out for a message. */
static void line_text(const char *data, int number, char *out, size_t size)
{
    const char *s = data;
    for (int i = 1; i < number && s; i++) {
        s = strchr(s, '\n');
        if (s)
            s++;
    }
    if (!s) {
        snprintf(out, size, "?");
        return;
    }
    size_t n = strcspn(s, "\r\n");
    snprintf(out, size, "%.*s", (int)(n < 80 ? n : 80), s);
}

int fin_config_read(const char *path, fin_config **out)
{
    int status = FIN_OK;
    char *data = NULL;
    size_t size = 0;
    fin_config *config = NULL;
    struct reader r;
    memset(&r, 0, sizeof r);
    *out = NULL;
    FIN_TRY(fin_file_read_all(path, &data, &size));
    if (strlen(data) != size) {
        status = fin_error(FIN_ERR_FORMAT, "%s: not a text file (NUL byte at offset %zu)", path,
                           strlen(data));
        goto cleanup;
    }
    /* Lines inih would cut. */
    int line = 1;
    for (const char *s = data; *s; line++) {
        size_t n = strcspn(s, "\n");
        size_t visible = (n > 0 && s[n - 1] == '\r') ? n - 1 : n;
        if (visible > LINE_LIMIT) {
            status = fin_error(FIN_ERR_FORMAT,
                               "%s: line %d is too long (%zu characters): inih's 200-character "
                               "line buffer holds at most %d; shorten or split it",
                               path, line, visible, LINE_LIMIT);
            goto cleanup;
        }
        s += n;
        if (*s == '\n')
            s++;
    }
    FIN_TRY(config_new(path, &config));
    r.config = config;
    r.path = path;
    r.next = data;
    r.end = data + size;
    int result = ini_parse_stream(read_line, &r, handle_key, &r);
    if (result > 0 && (!r.error_line || result < r.error_line)) {
        char text[96];
        line_text(data, result, text, sizeof text);
        status = fin_error(FIN_ERR_FORMAT,
                           "%s: line %d: expected '[section]' or 'key = value', got '%s'", path,
                           result, text);
        goto cleanup;
    }
    if (r.error_line) {
        status = r.status;
        if (r.message[0])
            fin_error(status, "%s: line %d: %s", path, r.error_line, r.message);
        goto cleanup;
    }
    if (result < 0) {
        status = fin_error(result == -2 ? FIN_ERR_MEMORY : FIN_ERR_IO, "%s: inih failed (%d)",
                           path, result);
        goto cleanup;
    }
    *out = config;
    config = NULL;
cleanup:
    fin_config_destroy(&config);
    fin_free(data);
    return status;
}

int fin_config_set(fin_config *config, const char *assignment)
{
    int status = FIN_OK;
    char why[400];
    char *copy = fin_strdup(assignment);
    if (!copy)
        return fin_error(FIN_ERR_MEMORY, "out of memory for a setting");
    char *equals = strchr(copy, '=');
    char *dot = equals ? memchr(copy, '.', (size_t)(equals - copy)) : NULL;
    if (!equals || !dot) {
        status = fin_error(FIN_ERR_USAGE, "--set '%s': expected section.key=value", assignment);
        goto cleanup;
    }
    *equals = '\0';
    *dot = '\0';
    char *section = trim(copy), *key = trim(dot + 1), *text = trim(equals + 1);
    if (!section_known(section)) {
        status = fin_error(FIN_ERR_USAGE, "--set '%s': unknown section [%s]; did you mean [%s]?",
                           assignment, section, closest_section(section));
        goto cleanup;
    }
    long i = find_index(section, key);
    if (i < 0) {
        const fin_config_key *near = closest_key(section, key);
        status = fin_error(FIN_ERR_USAGE,
                           "--set '%s': unknown key '%s' in [%s]; did you mean [%s] %s?",
                           assignment, key, section, near->section, near->key);
        goto cleanup;
    }
    status = convert(&fin_config_schema[i], text, &config->values[i], why, sizeof why);
    if (status == FIN_ERR_INPUT) {
        status = fin_error(FIN_ERR_USAGE, "--set '%s': [%s] %s: %s", assignment, section, key, why);
        goto cleanup;
    }
    if (status != FIN_OK)
        goto cleanup;
    config->values[i].is_set = 1;
    config->values[i].line = 0;
cleanup:
    fin_free(copy);
    return status;
}

/* Value of a REAL key by schema lookup, without the accessor's abort (keys may be
 * renamed by their owners; a missing one skips its check). */
static int real_if_known(const fin_config *config, const char *section, const char *key,
                         double *x)
{
    long i = find_index(section, key);
    if (i < 0 || fin_config_schema[i].type != FIN_KEY_REAL)
        return 0;
    *x = config->values[i].real;
    return 1;
}

int fin_config_check(const fin_config *config)
{
    /* pairs (lower, upper) that must satisfy lower <= upper (strict: lower < upper) */
    static const struct {
        const char *section, *lower, *upper;
        int strict;
    } pairs[] = {
        {"solver", "dt_min", "dt_initial", 0},
        {"solver", "dt_initial", "dt_max", 0},
        {"solver", "dt_max", "end_time", 0},
        {"chordae", "stretch_slack", "stretch_taut", 1},
    };
    const char *where = config->path && config->path[0] ? config->path : "settings";
    for (size_t i = 0; i < sizeof pairs / sizeof pairs[0]; i++) {
        double a, b;
        if (!real_if_known(config, pairs[i].section, pairs[i].lower, &a) ||
            !real_if_known(config, pairs[i].section, pairs[i].upper, &b))
            continue;
        if (pairs[i].strict ? !(a < b) : !(a <= b)) {
            const fin_config_key *k = fin_config_find_key(pairs[i].section, pairs[i].lower);
            const char *unit = k ? fin_dimension_unit(k->dimension) : "";
            char ta[64], tb[64];
            format_real(ta, sizeof ta, a);
            format_real(tb, sizeof tb, b);
            return fin_error(FIN_ERR_INPUT, "%s: [%s] %s (%s%s%s) must be %s %s (%s%s%s)", where,
                             pairs[i].section, pairs[i].lower, ta, unit[0] ? " " : "", unit,
                             pairs[i].strict ? "less than" : "at most", pairs[i].upper, tb,
                             unit[0] ? " " : "", unit);
        }
    }
    return FIN_OK;
}

int fin_config_load(const char *path, int n_sets, const char *const *sets, fin_config **out)
{
    int status = FIN_OK;
    fin_config *config = NULL;
    *out = NULL;
    FIN_TRY(path ? fin_config_read(path, &config) : fin_config_create_default(&config));
    for (int i = 0; i < n_sets; i++)
        FIN_TRY(fin_config_set(config, sets[i]));
    FIN_TRY(fin_config_check(config));
    *out = config;
    return FIN_OK;
cleanup:
    fin_config_destroy(&config);
    return status;
}

/* --- accessors --------------------------------------------------------- */

double fin_config_real(const fin_config *config, const char *section, const char *key)
{
    long i;
    schema_entry(section, key, &i, "fin_config_real", TYPE(FIN_KEY_REAL));
    return config->values[i].real;
}

long fin_config_int(const fin_config *config, const char *section, const char *key)
{
    long i;
    schema_entry(section, key, &i, "fin_config_int", TYPE(FIN_KEY_INT));
    return config->values[i].integer;
}

int fin_config_bool(const fin_config *config, const char *section, const char *key)
{
    long i;
    schema_entry(section, key, &i, "fin_config_bool", TYPE(FIN_KEY_BOOL));
    return config->values[i].boolean;
}

const char *fin_config_string(const fin_config *config, const char *section, const char *key)
{
    long i;
    schema_entry(section, key, &i, "fin_config_string",
                 TYPE(FIN_KEY_STRING) | TYPE(FIN_KEY_CHOICE) | TYPE(FIN_KEY_CHOICE_LIST) |
                     TYPE(FIN_KEY_REAL_LIST));
    const char *text = config->values[i].text;
    return text ? text : "";
}

const double *fin_config_real_list(const fin_config *config, const char *section, const char *key,
                                   size_t *count)
{
    long i;
    schema_entry(section, key, &i, "fin_config_real_list", TYPE(FIN_KEY_REAL_LIST));
    *count = config->values[i].list_size;
    return config->values[i].list;
}

int fin_config_has_word(const fin_config *config, const char *section, const char *key,
                        const char *word)
{
    long i;
    const fin_config_key *k = schema_entry(section, key, &i, "fin_config_has_word",
                                           TYPE(FIN_KEY_CHOICE) | TYPE(FIN_KEY_CHOICE_LIST));
    if (!choice_allowed(k->choices, word, strlen(word))) {
        fprintf(stderr, "finesse: internal error: fin_config_has_word: '%s' is not a choice of [%s] %s\n",
                word, section, key);
        fflush(stderr);
        abort();
    }
    const char *p = config->values[i].text ? config->values[i].text : "";
    size_t n = strlen(word);
    while (*p) {
        size_t m = strcspn(p, ",");
        if (m == n && strncmp(p, word, n) == 0)
            return 1;
        p += m + (p[m] == ',');
    }
    return 0;
}

int fin_config_is_set(const fin_config *config, const char *section, const char *key)
{
    long i = find_index(section, key);
    if (i < 0) {
        fprintf(stderr,
                "finesse: internal error: fin_config_is_set: setting [%s] %s is not in the "
                "schema (core/config_schema.c)\n",
                section, key);
        fflush(stderr);
        abort();
    }
    return config->values[i].is_set;
}

const char *fin_config_path(const fin_config *config)
{
    return config->path ? config->path : "";
}

int fin_config_file(const fin_config *config, const char *section, const char *key, char **path)
{
    const char *name = fin_config_string(config, section, key);
    *path = NULL;
    if (!name[0])
        return FIN_OK;
    const char *base = fin_config_path(config);
    const char *slash = strrchr(base, '/');
    size_t folder = (name[0] == '/' || !slash) ? 0 : (size_t)(slash - base) + 1;
    char *result = fin_malloc(folder + strlen(name) + 1);
    if (!result)
        return fin_error(FIN_ERR_MEMORY, "out of memory for a file name");
    memcpy(result, base, folder);
    strcpy(result + folder, name);
    *path = result;
    return FIN_OK;
}

/* --- JSON and INI output ----------------------------------------------- */

json_t *fin_config_to_json(const fin_config *config)
{
    json_t *root = json_object();
    if (!root)
        return NULL;
    for (size_t i = 0; i < config->n_keys; i++) {
        const fin_config_key *k = &fin_config_schema[i];
        const struct value *v = &config->values[i];
        json_t *section = json_object_get(root, k->section);
        if (!section) {
            section = json_object();
            if (!section || json_object_set_new(root, k->section, section) != 0)
                goto fail;
        }
        json_t *item = NULL;
        switch (k->type) {
        case FIN_KEY_REAL:
            item = json_real(v->real);
            break;
        case FIN_KEY_INT:
            item = json_integer(v->integer);
            break;
        case FIN_KEY_BOOL:
            item = json_boolean(v->boolean);
            break;
        case FIN_KEY_REAL_LIST:
            item = json_array();
            for (size_t j = 0; item && j < v->list_size; j++)
                if (json_array_append_new(item, json_real(v->list[j])) != 0) {
                    json_decref(item);
                    item = NULL;
                }
            break;
        default:
            item = json_string(v->text ? v->text : "");
        }
        if (!item || json_object_set_new(section, k->key, item) != 0)
            goto fail;
    }
    return root;
fail:
    json_decref(root);
    return NULL;
}

int fin_config_from_json(const json_t *object, fin_config **out)
{
    int status = FIN_OK;
    fin_config *config = NULL;
    char why[400], text[64];
    const char *section_name, *key_name;
    json_t *section, *item;
    *out = NULL;
    if (!json_is_object(object))
        return fin_error(FIN_ERR_FORMAT, "settings: expected a JSON object {section: {key: value}}");
    FIN_TRY(config_new("", &config));
    json_object_foreach((json_t *)object, section_name, section)
    {
        if (!json_is_object(section)) {
            status = fin_error(FIN_ERR_FORMAT, "settings: [%s] is not an object", section_name);
            goto cleanup;
        }
        json_object_foreach(section, key_name, item)
        {
            long i = find_index(section_name, key_name);
            if (i < 0) {
                status = fin_error(FIN_ERR_INPUT, "settings: unknown key [%s] %s", section_name,
                                   key_name);
                goto cleanup;
            }
            const fin_config_key *k = &fin_config_schema[i];
            struct value *v = &config->values[i];
            int ok = 1;
            why[0] = '\0';
            switch (k->type) {
            case FIN_KEY_REAL:
                ok = json_is_number(item) && isfinite(json_number_value(item)) &&
                     in_range(k->range, json_number_value(item), why, sizeof why);
                if (ok)
                    v->real = json_number_value(item);
                break;
            case FIN_KEY_INT:
                ok = json_is_integer(item) &&
                     in_range(k->range, (double)json_integer_value(item), why, sizeof why);
                if (ok)
                    v->integer = (long)json_integer_value(item);
                break;
            case FIN_KEY_BOOL:
                ok = json_is_boolean(item);
                if (ok)
                    v->boolean = json_is_true(item);
                break;
            case FIN_KEY_REAL_LIST: {
                ok = json_is_array(item);
                size_t n = ok ? json_array_size(item) : 0;
                double *list = NULL;
                char *joined = NULL;
                if (ok && n > 0) {
                    list = fin_calloc(n, sizeof *list);
                    joined = fin_malloc(n * 40 + 1);
                    if (!list || !joined) {
                        fin_free(list);
                        fin_free(joined);
                        status = fin_error(FIN_ERR_MEMORY, "out of memory for the settings");
                        goto cleanup;
                    }
                    joined[0] = '\0';
                    size_t used = 0;
                    for (size_t j = 0; ok && j < n; j++) {
                        json_t *x = json_array_get(item, j);
                        ok = json_is_number(x) && isfinite(json_number_value(x)) &&
                             in_range(k->range, json_number_value(x), why, sizeof why);
                        if (ok) {
                            list[j] = json_number_value(x);
                            format_real(text, sizeof text, list[j]);
                            used += (size_t)sprintf(joined + used, "%s%s%s%s", j ? ", " : "", text,
                                                    k->dimension ? " " : "",
                                                    fin_dimension_unit(k->dimension));
                        }
                    }
                }
                if (ok) {
                    value_clear(v);
                    v->list = list;
                    v->list_size = n;
                    v->text = joined;
                    if (!v->text)
                        v->text = fin_strdup("");
                    if (!v->text) {
                        status = fin_error(FIN_ERR_MEMORY, "out of memory for the settings");
                        goto cleanup;
                    }
                } else {
                    fin_free(list);
                    fin_free(joined);
                }
                break;
            }
            default:
                ok = json_is_string(item);
                if (ok) {
                    status = convert(k, json_string_value(item), v, why, sizeof why);
                    if (status == FIN_ERR_INPUT) {
                        status = fin_error(FIN_ERR_INPUT, "settings: [%s] %s: %s", section_name,
                                           key_name, why);
                        goto cleanup;
                    }
                    if (status != FIN_OK)
                        goto cleanup;
                }
            }
            if (!ok) {
                status = fin_error(FIN_ERR_INPUT, "settings: [%s] %s: %s", section_name, key_name,
                                   why[0] ? why : "wrong JSON type");
                goto cleanup;
            }
            v->is_set = 1;
        }
    }
    *out = config;
    config = NULL;
cleanup:
    fin_config_destroy(&config);
    return status;
}

void fin_config_write(const fin_config *config, FILE *stream, int set_only)
{
    const char *current = NULL;
    char number[64];
    for (size_t i = 0; i < config->n_keys; i++) {
        const fin_config_key *k = &fin_config_schema[i];
        const struct value *v = &config->values[i];
        if (set_only && !v->is_set)
            continue;
        if (!current || strcmp(current, k->section) != 0) {
            fprintf(stream, "%s[%s]\n", current ? "\n" : "", k->section);
            current = k->section;
        }
        fprintf(stream, "%s = ", k->key);
        switch (k->type) {
        case FIN_KEY_REAL:
            format_real(number, sizeof number, v->real);
            fprintf(stream, "%s%s%s", number, k->dimension ? " " : "",
                    fin_dimension_unit(k->dimension));
            break;
        case FIN_KEY_INT:
            fprintf(stream, "%ld", v->integer);
            break;
        case FIN_KEY_BOOL:
            fprintf(stream, "%s", v->boolean ? "true" : "false");
            break;
        case FIN_KEY_REAL_LIST:
            for (size_t j = 0; j < v->list_size; j++) {
                format_real(number, sizeof number, v->list[j]);
                fprintf(stream, "%s%s%s%s", j ? ", " : "", number, k->dimension ? " " : "",
                        fin_dimension_unit(k->dimension));
            }
            break;
        default:
            fprintf(stream, "%s", v->text ? v->text : "");
        }
        fputc('\n', stream);
    }
}

/* --- the README table -------------------------------------------------- */

/* Print a table cell with '|' escaped. */
static void print_cell(FILE *stream, const char *text)
{
    for (const char *c = text; *c; c++) {
        if (*c == '|')
            fputc('\\', stream);
        fputc(*c, stream);
    }
}

static void print_words(FILE *stream, const char *choices)
{
    for (const char *c = choices; *c; c++)
        if (*c == '|')
            fputs("`, `", stream);
        else
            fputc(*c, stream);
}

void fin_config_print_table(FILE *stream)
{
    fputs("| section | key | unit | default | meaning |\n", stream);
    fputs("|---|---|---|---|---|\n", stream);
    for (size_t i = 0; fin_config_schema[i].section; i++) {
        const fin_config_key *k = &fin_config_schema[i];
        fprintf(stream, "| `[%s]` | `%s` | ", k->section, k->key);
        switch (k->type) {
        case FIN_KEY_REAL:
        case FIN_KEY_REAL_LIST:
            fprintf(stream, "%s%s", k->type == FIN_KEY_REAL_LIST ? "list, " : "",
                    k->dimension ? fin_dimension_unit(k->dimension) : "1");
            break;
        case FIN_KEY_INT:
            fputs("integer", stream);
            break;
        case FIN_KEY_BOOL:
            fputs("yes/no", stream);
            break;
        case FIN_KEY_STRING:
            fputs("text", stream);
            break;
        case FIN_KEY_CHOICE:
            fputs("choice", stream);
            break;
        case FIN_KEY_CHOICE_LIST:
            fputs("list", stream);
            break;
        }
        fputs(" | ", stream);
        if (k->default_text && k->default_text[0]) {
            fputc('`', stream);
            print_cell(stream, k->default_text);
            fputc('`', stream);
        } else
            fputs("(empty)", stream);
        fputs(" | ", stream);
        print_cell(stream, k->meaning ? k->meaning : "");
        if (k->type == FIN_KEY_CHOICE || k->type == FIN_KEY_CHOICE_LIST) {
            fputs(k->type == FIN_KEY_CHOICE ? " One of `" : " Any of `", stream);
            print_words(stream, k->choices);
            fputs("`.", stream);
        }
        if (k->range) {
            fputs(" Range ", stream);
            print_cell(stream, k->range);
            if (k->dimension && k->type != FIN_KEY_INT)
                fprintf(stream, " %s", fin_dimension_unit(k->dimension));
            fputs(".", stream);
        }
        fputs(" |\n", stream);
    }
}
