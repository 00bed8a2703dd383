/* units.c: numbers with units ("13.3 kPa", "1.0 g/cm^3", "5 kPa/mm") to the
 * internal system mm - N - MPa - s - tonne/mm^3 - rad.
 *
 * The internal system is coherent: 1 N = 1 t mm / s^2 and 1 MPa = 1 N/mm^2,
 * so every unit is a scale factor times a product of base powers
 * length^a mass^b time^c angle^d (base units mm, t, s, rad).  A unit
 * expression is a product of atoms joined by '*' or '/' (each '/' divides by
 * the next atom only, "kg/m^3", "kPa/mm", "N/mm"), an atom being an optional
 * SI prefix (n u µ m c k M G) and a base (m g s N Pa Hz) or a fixed unit
 * (t, tonne, mmHg, rad, deg, min), with an optional exponent "^3" or "3".
 * "1/s" is allowed.  The expression's base powers must equal the powers of
 * the dimension asked for; its scale multiplies the number.
 *
 * Conversion factors (exact by definition except mmHg):
 *   1 m = 1e3 mm, 1 g = 1e-6 t, 1 N = 1 t mm/s^2, 1 Pa = 1e-6 MPa,
 *   1 mmHg = 133.322387415 Pa (conventional millimetre of mercury,
 *   13.5951 g/cm^3 x 9.80665 m/s^2 x 1 mm), 1 deg = pi/180 rad, 1 min = 60 s.
 * So 1 kPa = 1e-3 MPa, 1 mN = 1e-3 N, 1 ms = 1e-3 s, 1 g/cm^3 = 1e-9 t/mm^3,
 * 1 kg/m^3 = 1e-12 t/mm^3, 1 kPa/mm = 1e-3 MPa/mm.
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#include "units.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "log.h"

/** Powers of the base units mm, t, s, rad. */
struct powers {
    int length, mass, time, angle;
};

/* Per dimension: internal unit, name, example, powers. Indexed by enum fin_dimension. */
static const struct dimension_info {
    const char *unit;
    const char *name;
    const char *example;
    struct powers powers;
} dimensions[FIN_DIM_COUNT_] = {
    [FIN_DIM_NONE] = {"", "dimensionless number", "", {0, 0, 0, 0}},
    [FIN_DIM_LENGTH] = {"mm", "length", "0.39 mm", {1, 0, 0, 0}},
    [FIN_DIM_STRESS] = {"MPa", "stress", "13.3 kPa", {-1, 1, -2, 0}},
    [FIN_DIM_FORCE] = {"N", "force", "2000 mN", {1, 1, -2, 0}},
    [FIN_DIM_TIME] = {"s", "time", "50 ms", {0, 0, 1, 0}},
    [FIN_DIM_DENSITY] = {"t/mm^3", "density", "1.0 g/cm^3", {-3, 1, 0, 0}},
    [FIN_DIM_STIFFNESS] = {"MPa/mm", "stress per length", "5 kPa/mm", {-2, 1, -2, 0}},
    [FIN_DIM_FORCE_PER_LENGTH] = {"N/mm", "force per length", "2 N/mm", {0, 1, -2, 0}},
    [FIN_DIM_ANGLE] = {"rad", "angle", "30 deg", {0, 0, 0, 1}},
    [FIN_DIM_RATE] = {"1/s", "rate", "10 1/s", {0, 0, -1, 0}},
};

/* Base units and fixed units: name, scale to internal, powers, prefixes allowed. */
static const struct atom {
    const char *name;
    int exponent10;  /* scale to internal = mantissa * 10^exponent10 */
    double mantissa; /* 1 except for mmHg, deg, min */
    struct powers powers;
    int prefixable;
} atoms[] = {
    {"m", 3, 1.0, {1, 0, 0, 0}, 1},
    {"g", -6, 1.0, {0, 1, 0, 0}, 1},
    {"s", 0, 1.0, {0, 0, 1, 0}, 1},
    {"N", 0, 1.0, {1, 1, -2, 0}, 1},
    {"Pa", -6, 1.0, {-1, 1, -2, 0}, 1},
    {"Hz", 0, 1.0, {0, 0, -1, 0}, 1},
    {"t", 0, 1.0, {0, 1, 0, 0}, 0},
    {"tonne", 0, 1.0, {0, 1, 0, 0}, 0},
    {"mmHg", -6, 133.322387415, {-1, 1, -2, 0}, 0},
    {"rad", 0, 1.0, {0, 0, 0, 1}, 0},
    {"deg", 0, 0.017453292519943295, {0, 0, 0, 1}, 0}, /* pi/180 */
    {"min", 0, 60.0, {0, 0, 1, 0}, 0},
};

static const struct prefix {
    const char *name;
    int exponent10;
} prefixes[] = {
    {"n", -9}, {"u", -6}, {"\xc2\xb5", -6}, /* micro sign */
    {"\xce\xbc", -6},                       /* Greek mu */
    {"m", -3}, {"c", -2}, {"k", 3}, {"M", 6}, {"G", 9},
};

/* Spellings offered when a unit is unknown but matches one of these ignoring case. */
static const char *const common_units[] = {
    "mm", "um", "cm", "m", "N", "mN", "kN", "Pa", "kPa", "MPa", "GPa", "mmHg", "s", "ms",
    "us", "min", "g/cm^3", "kg/m^3", "t/mm^3", "MPa/mm", "kPa/mm", "N/mm", "N/m", "mN/mm",
    "deg", "rad", "1/s", "Hz", "g", "kg", "t",
};

/* Units listed per dimension in "expected a ..." messages. */
static const char *const usual_units[FIN_DIM_COUNT_] = {
    [FIN_DIM_NONE] = "",
    [FIN_DIM_LENGTH] = "mm, um, cm, m",
    [FIN_DIM_STRESS] = "Pa, kPa, MPa, mmHg",
    [FIN_DIM_FORCE] = "N, mN, kN",
    [FIN_DIM_TIME] = "s, ms, us",
    [FIN_DIM_DENSITY] = "g/cm^3, kg/m^3, t/mm^3",
    [FIN_DIM_STIFFNESS] = "kPa/mm, MPa/mm, N/mm^3",
    [FIN_DIM_FORCE_PER_LENGTH] = "N/mm, mN/mm, N/m",
    [FIN_DIM_ANGLE] = "deg, rad",
    [FIN_DIM_RATE] = "1/s, Hz",
};

static int valid_dimension(enum fin_dimension dimension)
{
    return (int)dimension >= 0 && dimension < FIN_DIM_COUNT_;
}

const char *fin_dimension_unit(enum fin_dimension dimension)
{
    return valid_dimension(dimension) ? dimensions[dimension].unit : "?";
}

const char *fin_dimension_name(enum fin_dimension dimension)
{
    return valid_dimension(dimension) ? dimensions[dimension].name : "unknown dimension";
}

const char *fin_dimension_example(enum fin_dimension dimension)
{
    return valid_dimension(dimension) ? dimensions[dimension].example : "";
}

static int same_powers(struct powers a, struct powers b)
{
    return a.length == b.length && a.mass == b.mass && a.time == b.time && a.angle == b.angle;
}

/* Resolve one atom name (no exponent) to scale (mantissa * 10^exponent10) and
 * powers; 0 if unknown. */
static int resolve_atom(const char *name, size_t length, double *mantissa, int *exponent10,
                        struct powers *powers)
{
    for (size_t i = 0; i < sizeof atoms / sizeof atoms[0]; i++)
        if (strlen(atoms[i].name) == length && memcmp(atoms[i].name, name, length) == 0) {
            *mantissa = atoms[i].mantissa;
            *exponent10 = atoms[i].exponent10;
            *powers = atoms[i].powers;
            return 1;
        }
    for (size_t p = 0; p < sizeof prefixes / sizeof prefixes[0]; p++) {
        size_t pl = strlen(prefixes[p].name);
        if (length <= pl || memcmp(prefixes[p].name, name, pl) != 0)
            continue;
        for (size_t i = 0; i < sizeof atoms / sizeof atoms[0]; i++)
            if (atoms[i].prefixable && strlen(atoms[i].name) == length - pl &&
                memcmp(atoms[i].name, name + pl, length - pl) == 0) {
                *mantissa = atoms[i].mantissa;
                *exponent10 = prefixes[p].exponent10 + atoms[i].exponent10;
                *powers = atoms[i].powers;
                return 1;
            }
    }
    return 0;
}

static int atom_char(unsigned char c)
{
    return isalpha(c) || c >= 0x80; /* letters and the bytes of µ / μ */
}

/*
 * Parse a unit expression (no spaces) into scale = mantissa * 10^exponent10 and
 * powers (kept apart so that decimal prefixes convert with one correctly rounded
 * multiplication or division).  Returns 0 on success, or 1 with the offending
 * atom's span in *bad / *bad_length.
 */
static int parse_unit(const char *text, double *mantissa, int *exponent10, struct powers *powers,
                      const char **bad, size_t *bad_length)
{
    const char *s = text;
    double total = 1.0;
    int total10 = 0;
    struct powers sum = {0, 0, 0, 0};
    int sign = 1, first = 1;
    for (;;) {
        const char *start = s;
        double atom_mantissa = 1.0;
        int atom10 = 0;
        struct powers p = {0, 0, 0, 0};
        if (first && *s == '1' && s[1] == '/') {
            s++; /* "1/s": a bare 1 as numerator */
        } else {
            while (atom_char((unsigned char)*s))
                s++;
            if (s == start || !resolve_atom(start, (size_t)(s - start), &atom_mantissa, &atom10, &p)) {
                const char *end = s;
                while (*end && *end != '/' && *end != '*')
                    end++;
                *bad = start;
                *bad_length = (size_t)((end > start ? end : start + 1) - start);
                if (!*start)
                    *bad_length = 0;
                return 1;
            }
            int exponent = 1;
            if (*s == '^' || isdigit((unsigned char)*s)) {
                const char *e = s + (*s == '^');
                int negative = 0;
                if (*e == '-') {
                    negative = 1;
                    e++;
                }
                if (!isdigit((unsigned char)*e) || isdigit((unsigned char)e[1])) {
                    *bad = start;
                    *bad_length = strlen(start);
                    return 1;
                }
                exponent = (*e - '0') * (negative ? -1 : 1);
                s = e + 1;
            }
            int power = sign * exponent;
            total *= pow(atom_mantissa, power);
            total10 += atom10 * power;
            sum.length += power * p.length;
            sum.mass += power * p.mass;
            sum.time += power * p.time;
            sum.angle += power * p.angle;
        }
        first = 0;
        if (*s == '\0')
            break;
        if (*s == '/')
            sign = -1;
        else if (*s == '*')
            sign = 1;
        else {
            *bad = start;
            *bad_length = strlen(start);
            return 1;
        }
        s++;
    }
    *mantissa = total;
    *exponent10 = total10;
    *powers = sum;
    return 0;
}

/* The dimension whose powers these are, or FIN_DIM_COUNT_ if none. */
static enum fin_dimension dimension_of(struct powers powers)
{
    for (int d = 0; d < FIN_DIM_COUNT_; d++)
        if (same_powers(dimensions[d].powers, powers))
            return (enum fin_dimension)d;
    return FIN_DIM_COUNT_;
}

static const char *article(const char *noun)
{
    return strchr("aeiou", noun[0]) ? "an" : "a";
}

int fin_units_parse(const char *text, enum fin_dimension dimension, double *value, char *why,
                    unsigned long why_size)
{
    char unit[64];
    if (!valid_dimension(dimension))
        return fin_error(FIN_ERR_INTERNAL, "fin_units_parse: bad dimension %d", (int)dimension);
    const struct dimension_info *info = &dimensions[dimension];
    const char *s = text;
    while (isspace((unsigned char)*s))
        s++;
    if (*s == '\0') {
        if (dimension == FIN_DIM_NONE)
            snprintf(why, why_size, "missing value: expected a number");
        else
            snprintf(why, why_size, "missing value: expected %s %s such as %s",
                     article(info->name), info->name, info->example);
        return FIN_ERR_INPUT;
    }
    /* The number: only digits, sign, point and exponent (no hex, inf, nan). */
    const char *n = s;
    if (*n == '+' || *n == '-')
        n++;
    if (!isdigit((unsigned char)*n) && !(*n == '.' && isdigit((unsigned char)n[1]))) {
        snprintf(why, why_size, "'%s' is not a number", s);
        return FIN_ERR_INPUT;
    }
    errno = 0;
    char *end = NULL;
    double number = strtod(s, &end);
    for (const char *c = s; c < end; c++)
        if (!(isdigit((unsigned char)*c) || strchr("+-.eE", *c))) {
            snprintf(why, why_size, "'%s' is not a decimal number", s);
            return FIN_ERR_INPUT;
        }
    if (!isfinite(number) || (errno == ERANGE && fabs(number) > 1.0)) {
        snprintf(why, why_size, "'%.*s' is not a finite number", (int)(end - s), s);
        return FIN_ERR_INPUT;
    }
    if (errno == ERANGE) /* underflow: so small that it is zero */
        number = 0.0;
    const char *u = end;
    while (isspace((unsigned char)*u))
        u++;
    size_t unit_length = 0;
    while (u[unit_length] && !isspace((unsigned char)u[unit_length]))
        unit_length++;
    const char *after = u + unit_length;
    while (isspace((unsigned char)*after))
        after++;
    if (unit_length > 0 && u == end && *u == ',') {
        snprintf(why, why_size, "'%s' is not a number (the decimal point is '.')", s);
        return FIN_ERR_INPUT;
    }
    if (unit_length > 0 && !atom_char((unsigned char)*u) && !(u[0] == '1' && u[1] == '/')) {
        snprintf(why, why_size, "'%s' is not a number: '%.*s' follows %.*s", s, (int)unit_length,
                 u, (int)(end - s), s);
        return FIN_ERR_INPUT;
    }
    if (*after) {
        snprintf(why, why_size, "trailing text '%s' after '%.*s'", after, (int)(u + unit_length - s),
                 s);
        return FIN_ERR_INPUT;
    }
    if (unit_length == 0) {
        if (dimension != FIN_DIM_NONE) {
            snprintf(why, why_size, "missing unit: expected %s %s such as %s", article(info->name),
                     info->name, info->example);
            return FIN_ERR_INPUT;
        }
        *value = number;
        return FIN_OK;
    }
    if (dimension == FIN_DIM_NONE) {
        snprintf(why, why_size, "a dimensionless number takes no unit, got '%.*s'",
                 (int)unit_length, u);
        return FIN_ERR_INPUT;
    }
    if (unit_length >= sizeof unit) {
        snprintf(why, why_size, "unknown unit '%.*s...'", 20, u);
        return FIN_ERR_INPUT;
    }
    memcpy(unit, u, unit_length);
    unit[unit_length] = '\0';
    double mantissa = 1.0;
    int exponent10 = 0;
    struct powers powers;
    const char *bad = NULL;
    size_t bad_length = 0;
    if (parse_unit(unit, &mantissa, &exponent10, &powers, &bad, &bad_length) != 0) {
        for (size_t i = 0; i < sizeof common_units / sizeof common_units[0]; i++)
            if (strcasecmp(unit, common_units[i]) == 0) {
                snprintf(why, why_size, "unknown unit '%s'; did you mean %s?", unit,
                         common_units[i]);
                return FIN_ERR_INPUT;
            }
        if (bad_length == 0 || bad_length == unit_length)
            snprintf(why, why_size, "unknown unit '%s': expected %s %s in %s", unit,
                     article(info->name), info->name, usual_units[dimension]);
        else
            snprintf(why, why_size, "unknown unit '%.*s' in '%s': expected %s %s in %s",
                     (int)bad_length, bad, unit, article(info->name), info->name,
                     usual_units[dimension]);
        return FIN_ERR_INPUT;
    }
    if (!same_powers(powers, info->powers)) {
        enum fin_dimension is = dimension_of(powers);
        if (is != FIN_DIM_COUNT_ && is != FIN_DIM_NONE)
            snprintf(why, why_size, "%s is %s %s, expected %s %s such as %s", unit,
                     article(dimensions[is].name), dimensions[is].name, article(info->name),
                     info->name, info->example);
        else
            snprintf(why, why_size, "%s is not %s %s; expected a unit such as %s", unit,
                     article(info->name), info->name, usual_units[dimension]);
        return FIN_ERR_INPUT;
    }
    double converted = number * mantissa;
    if (exponent10 > 300 || exponent10 < -300) {
        snprintf(why, why_size, "unit '%s' is out of range", unit);
        return FIN_ERR_INPUT;
    }
    /* powers of ten up to 1e22 are exact doubles: one rounding per factor */
    for (int e = exponent10; e > 0; e -= 22)
        converted *= pow(10.0, e > 22 ? 22 : e);
    for (int e = -exponent10; e > 0; e -= 22)
        converted /= pow(10.0, e > 22 ? 22 : e);
    if (!isfinite(converted)) {
        snprintf(why, why_size, "'%s' overflows when converted to %s", s, info->unit);
        return FIN_ERR_INPUT;
    }
    *value = converted;
    return FIN_OK;
}
