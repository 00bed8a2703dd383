/* units.h: physical dimensions and unit conversion to the internal system
 * mm - N - MPa - s - tonne/mm^3 (so 1 kPa = 1e-3 MPa, 1 mN = 1e-3 N,
 * 1 ms = 1e-3 s, 1 g/cm^3 = 1e-9 t/mm^3, 1 mmHg = 133.322 Pa).
 *
 * Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later.
 */
#ifndef FIN_UNITS_H
#define FIN_UNITS_H

enum fin_dimension {
    FIN_DIM_NONE = 0,      /**< dimensionless; a unit is an error */
    FIN_DIM_LENGTH,        /**< mm */
    FIN_DIM_STRESS,        /**< MPa (pressure, moduli) */
    FIN_DIM_FORCE,         /**< N */
    FIN_DIM_TIME,          /**< s */
    FIN_DIM_DENSITY,       /**< tonne/mm^3 */
    FIN_DIM_STIFFNESS,     /**< MPa/mm (penalty: traction per gap) */
    FIN_DIM_FORCE_PER_LENGTH, /**< N/mm (line loads, spring stiffness) */
    FIN_DIM_ANGLE,         /**< rad (deg accepted) */
    FIN_DIM_RATE,          /**< 1/s (mass-proportional Rayleigh damping; Hz accepted) */
    FIN_DIM_COUNT_         /**< number of dimensions (not a dimension) */
};

/** Internal unit name of a dimension ("mm", "MPa", ...; "" for none). */
const char *fin_dimension_unit(enum fin_dimension dimension);
/** Human name of a dimension ("length", "stress", ...). */
const char *fin_dimension_name(enum fin_dimension dimension);
/** An example value with a usual unit ("13.3 kPa"; "" for none), for messages. */
const char *fin_dimension_example(enum fin_dimension dimension);

/**
 * Parse "13.3 kPa" (number, optional space, unit) for @p dimension into the
 * internal unit.  A missing unit for a dimensional quantity, a unit of another
 * dimension, an unknown unit or a non-finite number is an error; the message
 * (without file/key context, which the caller adds) goes to @p why.
 */
int fin_units_parse(const char *text, enum fin_dimension dimension, double *value, char *why,
                    unsigned long why_size);

#endif /* FIN_UNITS_H */
