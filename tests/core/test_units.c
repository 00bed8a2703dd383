/* test_units.c: every unit the case files accept, and every way a value can be wrong.
 *
 * Expected values are the definitions (1 kPa = 1e-3 MPa, 1 mmHg = 133.322387415 Pa,
 * 1 g/cm^3 = 1e-9 t/mm^3, ...), written out by hand, not computed by the code
 * under test.  Tolerance: relative 4e-16 (two roundings: the number is read by
 * strtod and scaled by one multiplication or division per decimal factor, each
 * correctly rounded to half an ulp, 1.1e-16), 1e-15 where a non-decimal factor
 * (mmHg, deg, min) adds one more rounding.
 */
#include "log.h"
#include "test.h"
#include "units.h"

#include <string.h>

struct good {
    const char *text;
    enum fin_dimension dimension;
    double expected; /* internal units */
};

static void test_units_values(void)
{
    static const struct good cases[] = {
        {"13.3 kPa", FIN_DIM_STRESS, 0.0133},
        {"13.3kPa", FIN_DIM_STRESS, 0.0133},
        {"  13.3   kPa  ", FIN_DIM_STRESS, 0.0133},
        {"2 MPa", FIN_DIM_STRESS, 2.0},
        {"1 GPa", FIN_DIM_STRESS, 1000.0},
        {"250 Pa", FIN_DIM_STRESS, 250e-6},
        {"1E3 Pa", FIN_DIM_STRESS, 1e-3},
        {"-5 kPa", FIN_DIM_STRESS, -0.005},
        {"0.39 mm", FIN_DIM_LENGTH, 0.39},
        {"+3 mm", FIN_DIM_LENGTH, 3.0},
        {".5 mm", FIN_DIM_LENGTH, 0.5},
        {"5. mm", FIN_DIM_LENGTH, 5.0},
        {"390 um", FIN_DIM_LENGTH, 0.39},
        {"390 \xc2\xb5m", FIN_DIM_LENGTH, 0.39}, /* micro sign */
        {"390 \xce\xbcm", FIN_DIM_LENGTH, 0.39}, /* Greek mu */
        {"2.5 cm", FIN_DIM_LENGTH, 25.0},
        {"0.034 m", FIN_DIM_LENGTH, 34.0},
        {"100 nm", FIN_DIM_LENGTH, 1e-4},
        {"2000 mN", FIN_DIM_FORCE, 2.0},
        {"6.0 N", FIN_DIM_FORCE, 6.0},
        {"0.5 kN", FIN_DIM_FORCE, 500.0},
        {"50 ms", FIN_DIM_TIME, 0.05},
        {"1e-4 s", FIN_DIM_TIME, 1e-4},
        {"1e-8s", FIN_DIM_TIME, 1e-8},
        {"20 us", FIN_DIM_TIME, 2e-5},
        {"1.0 g/cm^3", FIN_DIM_DENSITY, 1e-9},
        {"1.0 g/cm3", FIN_DIM_DENSITY, 1e-9},
        {"1000 kg/m^3", FIN_DIM_DENSITY, 1e-9},
        {"1 kg/m^3", FIN_DIM_DENSITY, 1e-12},
        {"1e-9 t/mm^3", FIN_DIM_DENSITY, 1e-9},
        {"1 tonne/mm^3", FIN_DIM_DENSITY, 1.0},
        {"5 kPa/mm", FIN_DIM_STIFFNESS, 0.005},
        {"1 MPa/mm", FIN_DIM_STIFFNESS, 1.0},
        {"3 N/mm^3", FIN_DIM_STIFFNESS, 3.0},
        {"5 kPa/m", FIN_DIM_STIFFNESS, 5e-6},
        {"2 N/mm", FIN_DIM_FORCE_PER_LENGTH, 2.0},
        {"2 N/m", FIN_DIM_FORCE_PER_LENGTH, 2e-3},
        {"2 mN/mm", FIN_DIM_FORCE_PER_LENGTH, 2e-3},
        {"4 MPa*mm", FIN_DIM_FORCE_PER_LENGTH, 4.0},
        {"1 rad", FIN_DIM_ANGLE, 1.0},
        {"10 1/s", FIN_DIM_RATE, 10.0},
        {"10 Hz", FIN_DIM_RATE, 10.0},
        {"3 kHz", FIN_DIM_RATE, 3000.0},
        {"2 s^-1", FIN_DIM_RATE, 2.0},
        {"0.3", FIN_DIM_NONE, 0.3},
        {"1e-3", FIN_DIM_NONE, 1e-3},
        {"-2", FIN_DIM_NONE, -2.0},
        {"1e-400 mm", FIN_DIM_LENGTH, 0.0}, /* underflow reads as zero */
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        double x = -1.0;
        char why[256] = "";
        int status = fin_units_parse(cases[i].text, cases[i].dimension, &x, why, sizeof why);
        TEST_CHECK(status == FIN_OK, "'%s' as %s: %s", cases[i].text,
                   fin_dimension_name(cases[i].dimension), why);
        TEST_CLOSE(x, cases[i].expected, 0.0, 4e-16,
                   "decimal scaling: strtod plus one correctly rounded operation per factor");
    }
}

/* Units with a non-decimal factor: one more rounding. */
static void test_units_non_decimal(void)
{
    double x;
    char why[256];
    TEST_OK(fin_units_parse("100 mmHg", FIN_DIM_STRESS, &x, why, sizeof why));
    TEST_CLOSE(x, 0.0133322387415, 0.0, 1e-15, "mmHg = 133.322387415 Pa, exact by definition");
    TEST_OK(fin_units_parse("75 mmHg", FIN_DIM_STRESS, &x, why, sizeof why));
    TEST_CLOSE(x, 0.00999917905612, 0.0, 1e-12, "paper: 10 kPa (75 mm Hg), 12 digits written");
    TEST_OK(fin_units_parse("30 deg", FIN_DIM_ANGLE, &x, why, sizeof why));
    TEST_CLOSE(x, 0.52359877559829887, 0.0, 1e-15, "pi/6");
    TEST_OK(fin_units_parse("180deg", FIN_DIM_ANGLE, &x, why, sizeof why));
    TEST_CLOSE(x, 3.14159265358979324, 0.0, 1e-15, "pi");
    TEST_OK(fin_units_parse("2 min", FIN_DIM_TIME, &x, why, sizeof why));
    TEST_CLOSE(x, 120.0, 0.0, 1e-15, "1 min = 60 s");
}

struct bad {
    const char *text;
    enum fin_dimension dimension;
    const char *message; /* expected part of the reason */
};

static void test_units_errors(void)
{
    static const struct bad cases[] = {
        {"13.3", FIN_DIM_STRESS, "missing unit: expected a stress such as 13.3 kPa"},
        {"0.39", FIN_DIM_LENGTH, "missing unit: expected a length such as 0.39 mm"},
        {"2000", FIN_DIM_FORCE, "missing unit: expected a force such as 2000 mN"},
        {"50", FIN_DIM_TIME, "missing unit: expected a time such as 50 ms"},
        {"1.0", FIN_DIM_DENSITY, "missing unit: expected a density such as 1.0 g/cm^3"},
        {"5", FIN_DIM_STIFFNESS, "missing unit: expected a stress per length such as 5 kPa/mm"},
        {"2", FIN_DIM_FORCE_PER_LENGTH, "missing unit: expected a force per length"},
        {"30", FIN_DIM_ANGLE, "missing unit: expected an angle such as 30 deg"},
        {"13.3 mm", FIN_DIM_STRESS, "mm is a length, expected a stress"},
        {"0.39 kPa", FIN_DIM_LENGTH, "kPa is a stress, expected a length"},
        {"5 kPa", FIN_DIM_STIFFNESS, "kPa is a stress, expected a stress per length"},
        {"2 N", FIN_DIM_FORCE_PER_LENGTH, "N is a force, expected a force per length"},
        {"50 Hz", FIN_DIM_TIME, "Hz is a rate, expected a time"},
        {"1 mm^2", FIN_DIM_LENGTH, "mm^2 is not a length"},
        {"1 g", FIN_DIM_DENSITY, "g is not a density"},
        {"13.3 kpa", FIN_DIM_STRESS, "unknown unit 'kpa'; did you mean kPa?"},
        {"13.3 KPA", FIN_DIM_STRESS, "did you mean kPa?"},
        {"1 MM", FIN_DIM_LENGTH, "did you mean mm?"},
        {"1 furlong", FIN_DIM_LENGTH, "unknown unit 'furlong': expected a length in mm, um, cm, m"},
        {"1 kPa/xx", FIN_DIM_STIFFNESS, "unknown unit 'xx' in 'kPa/xx'"},
        {"1 kPa/", FIN_DIM_STIFFNESS, "unknown unit 'kPa/'"},
        {"1 mm^", FIN_DIM_LENGTH, "unknown unit 'mm^'"},
        {"1 mm^12", FIN_DIM_LENGTH, "unknown unit"},
        {"1 mdeg", FIN_DIM_ANGLE, "unknown unit 'mdeg'"}, /* no prefixes on fixed units */
        {"13.3 kPa x", FIN_DIM_STRESS, "trailing text 'x' after '13.3 kPa'"},
        {"13.3 kPa 2", FIN_DIM_STRESS, "trailing text '2'"},
        {"13.3.3 kPa", FIN_DIM_STRESS, "is not a number"},
        {"13.3 4 kPa", FIN_DIM_STRESS, "is not a number"},
        {"abc", FIN_DIM_STRESS, "'abc' is not a number"},
        {"kPa", FIN_DIM_STRESS, "'kPa' is not a number"},
        {"", FIN_DIM_STRESS, "missing value: expected a stress such as 13.3 kPa"},
        {"   ", FIN_DIM_NONE, "missing value"},
        {"nan", FIN_DIM_NONE, "is not a number"},
        {"inf kPa", FIN_DIM_STRESS, "is not a number"},
        {"-inf", FIN_DIM_NONE, "is not a number"},
        {"1e999 kPa", FIN_DIM_STRESS, "not a finite number"},
        {"0x10 mm", FIN_DIM_LENGTH, "not a decimal number"},
        {"0.5 mm", FIN_DIM_NONE, "a dimensionless number takes no unit, got 'mm'"},
        {"0.5 x", FIN_DIM_NONE, "takes no unit"},
        {"0.5 0.3", FIN_DIM_NONE, "is not a number"},
        {"13,3 kPa", FIN_DIM_STRESS, "is not a number (the decimal point is '.')"},
        {"13.3 /kPa", FIN_DIM_STRESS, "is not a number"},
        {"1.5e", FIN_DIM_NONE, "takes no unit"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        double x = 42.0;
        char why[256] = "";
        int status = fin_units_parse(cases[i].text, cases[i].dimension, &x, why, sizeof why);
        TEST_CHECK(status == FIN_ERR_INPUT, "'%s' as %s was accepted (%g)", cases[i].text,
                   fin_dimension_name(cases[i].dimension), x);
        TEST_CHECK(x == 42.0, "'%s': the value was written on failure", cases[i].text);
        TEST_CHECK(strstr(why, cases[i].message) != NULL, "'%s': reason '%s' lacks '%s'",
                   cases[i].text, why, cases[i].message);
    }
    /* A tiny reason buffer is cut, not overrun. */
    char small[8];
    double x;
    TEST_CHECK(fin_units_parse("13.3", FIN_DIM_STRESS, &x, small, sizeof small) == FIN_ERR_INPUT,
               "short buffer");
    TEST_CHECK(strlen(small) == sizeof small - 1, "reason cut to the buffer");
}

/* Every dimension has a unit, a name and an example that parses to the internal unit. */
static void test_units_dimension_tables(void)
{
    for (int d = 0; d < FIN_DIM_COUNT_; d++) {
        const char *unit = fin_dimension_unit((enum fin_dimension)d);
        const char *example = fin_dimension_example((enum fin_dimension)d);
        TEST_CHECK(fin_dimension_name((enum fin_dimension)d)[0] != '\0', "name of %d", d);
        char text[64], why[256];
        double x = 0;
        snprintf(text, sizeof text, "2.5 %s", unit);
        TEST_CHECK(fin_units_parse(text, (enum fin_dimension)d, &x, why, sizeof why) == FIN_OK &&
                       x == 2.5,
                   "internal unit '%s' of %s reads back as itself: %s", unit,
                   fin_dimension_name((enum fin_dimension)d), why);
        if (d != FIN_DIM_NONE)
            TEST_CHECK(fin_units_parse(example, (enum fin_dimension)d, &x, why, sizeof why) ==
                           FIN_OK,
                       "example '%s' parses: %s", example, why);
    }
    TEST_CHECK(strcmp(fin_dimension_unit(FIN_DIM_STRESS), "MPa") == 0, "stress in MPa");
    TEST_CHECK(strcmp(fin_dimension_unit(FIN_DIM_DENSITY), "t/mm^3") == 0, "density in t/mm^3");
    fin_log_capture(1);
    double x;
    char why[64];
    TEST_CHECK(fin_units_parse("1 mm", FIN_DIM_COUNT_, &x, why, sizeof why) == FIN_ERR_INTERNAL,
               "bad dimension is an internal error");
    fin_log_capture(0);
}

TEST_MAIN(TEST(test_units_values), TEST(test_units_non_decimal), TEST(test_units_errors),
          TEST(test_units_dimension_tables))
