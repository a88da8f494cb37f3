/*
 * units.h - the one table of units every reader, writer and command uses
 * (docs/runfile.md "Units"): force, time, angle, length, mass, pressure
 * and temperature, each unit with its exact factor to SI
 * (SI = value * factor + offset; the offset is non-zero only for degC and
 * degF). Factors are the exact definitions of NIST SP 811 (2008),
 * appendix B: the international foot, inch and pound of 1959, standard
 * gravity g0 = 9.80665 m/s^2 (CGPM 1901), so lbf = 0.45359237 kg * g0.
 *
 * What the table serves:
 *   - lookups by symbol or alias ("N", "lbf", "millis", "grams", "psi");
 *   - values with a unit suffix, "62mm", "2.4in", "5 kgf", "300psi",
 *     "20degC" (ad_unit_parse_value);
 *   - SI and back (ad_unit_to_si / ad_unit_from_si);
 *   - the unit systems si and us choosing a display unit per quantity, with
 *     per-quantity overrides (struct ad_unit_prefs);
 *   - column headers of foreign logs: "time_s", "thrust_n", "Force (lbf)",
 *     "t[ms]", and the bare names loggers write, "millis", "micros",
 *     "grams", "kg", "lbs", "lbf", "N" (ad_unit_split_column).
 *
 * A load cell logged in mass units ("grams", "kg", "lbs") measures a
 * weight: as a force it is mass * g0 (ad_unit_force_factor).
 */
#ifndef AD_UNITS_H
#define AD_UNITS_H

#include <stddef.h>

#include "common/err.h"

/* Exact definitions (NIST SP 811, appendix B.8). */
#define AD_G0 9.80665			/* standard gravity, m/s^2 (CGPM 1901) */
#define AD_LB_KG 0.45359237		/* avoirdupois pound (1959) */
#define AD_OZ_KG (AD_LB_KG / 16.0)
#define AD_IN_M 0.0254			/* international inch (1959) */
#define AD_FT_M 0.3048			/* international foot (1959) */
#define AD_LBF_N 4.4482216152605	/* = AD_LB_KG * AD_G0, exactly */
#define AD_KGF_N AD_G0
#define AD_GF_N (AD_G0 / 1000.0)
#define AD_PSI_PA (AD_LBF_N / (AD_IN_M * AD_IN_M))	/* 6894.757293168... */
#define AD_ZERO_C_K 273.15		/* 0 degC in kelvin (exact) */
#define AD_PI 3.14159265358979323846
#define AD_DEG_RAD (AD_PI / 180.0)		/* radians in a degree */
#define AD_DEG_PER_RAD (180.0 / AD_PI)	/* degrees in a radian (rad times this is deg) */

enum ad_quantity {
	AD_Q_FORCE,
	AD_Q_TIME,
	AD_Q_ANGLE,
	AD_Q_LENGTH,
	AD_Q_MASS,
	AD_Q_PRESSURE,
	AD_Q_TEMPERATURE,
	AD_Q_COUNT,
	AD_Q_ANY = -1,		/* lookups: any quantity */
};

enum ad_unit_system { AD_UNITS_SI, AD_UNITS_US };

struct ad_unit {
	const char *symbol;	/* canonical spelling: "N", "lbf", "mm", "degC" */
	enum ad_quantity quantity;
	double factor;		/* SI = value * factor + offset */
	double offset;
	const char *name;	/* "pound-force", for help texts */
	int common;		/* listed in messages ("N|kN|lbf|kgf|gf") */
};

/* "force", "time", ... (the run file's channel.NAME.quantity words); NULL for a bad q. */
const char *ad_quantity_name(enum ad_quantity q);
/* The quantity named so (case-insensitive); AD_Q_ANY when none. */
enum ad_quantity ad_quantity_from_name(const char *name);
/* The SI unit of q ("N", "s", "rad", "m", "kg", "Pa", "K"). */
const struct ad_unit *ad_unit_si(enum ad_quantity q);

/*
 * The unit spelled s, of quantity q (AD_Q_ANY: of any quantity): its
 * symbol or an alias ("millis" -> ms, "lbs" -> lb, "inches" -> in,
 * "°C" -> degC), exactly, else case-insensitively when that matches only
 * one unit ("thrust_n" names N). NULL when none (or s is NULL).
 */
const struct ad_unit *ad_unit_find(const char *s, enum ad_quantity q);
/* The i-th unit of the table (NULL past the end), for listings. */
const struct ad_unit *ad_unit_at(size_t i);
/* "N|kN|lbf|kgf|gf": the common units of q, joined by sep, into buf. */
const char *ad_unit_list(enum ad_quantity q, const char *sep, char *buf, size_t size);

static inline double ad_unit_to_si(const struct ad_unit *u, double v)
{
	return v * u->factor + u->offset;
}

static inline double ad_unit_from_si(const struct ad_unit *u, double si)
{
	return (si - u->offset) / u->factor;
}

/*
 * Newtons per unit of u when u measures a force: a force unit's factor,
 * or a mass unit's factor times g0 (a weight, as load-cell loggers write
 * "grams"). Returns 0, or AD_ERR_ARG when u is neither.
 */
int ad_unit_force_factor(const struct ad_unit *u, double *n_per_unit);

/*
 * Parses text as a value of quantity q with an optional unit suffix
 * ("62mm", "2.4 in", "5 kgf", "300psi", "20degC", "-40 °F"): a decimal
 * number (sign, digits, point, exponent; no hex, inf or nan), blanks,
 * the unit. Without a suffix the value is in default_unit (NULL: a unit
 * is required). *si receives the value in SI; *unit (may be NULL) the
 * unit used. A force accepts mass units as weights (ad_unit_force_factor).
 * Errors: AD_ERR_ARG, with a message naming text and the units of q.
 */
int ad_unit_parse_value(const char *text, enum ad_quantity q,
			const struct ad_unit *default_unit, double *si,
			const struct ad_unit **unit, struct ad_error *err);

/* "si" or "us" (case-insensitive) -> *sys; AD_ERR_ARG otherwise. */
int ad_unit_system_parse(const char *s, enum ad_unit_system *sys);
/*
 * The display unit of q in a system: SI shows N, s, deg, m, kg, kPa,
 * degC; US shows lbf, s, deg, ft, lb, psi, degF. fine = 1 picks the unit
 * for small dimensions (mm / in for a motor's diameter, g / oz).
 */
const struct ad_unit *ad_unit_display(enum ad_quantity q, enum ad_unit_system sys, int fine);

/* A user's display choice: a system, overridden per quantity. */
struct ad_unit_prefs {
	enum ad_unit_system system;
	const struct ad_unit *unit[AD_Q_COUNT];	/* NULL: the system's */
};

void ad_unit_prefs_init(struct ad_unit_prefs *p, enum ad_unit_system sys);
/*
 * Applies "si", "us", or "QUANTITY=UNIT[,QUANTITY=UNIT...]"
 * ("us,force=N", "length=mm"). AD_ERR_ARG with a message otherwise.
 */
int ad_unit_prefs_parse(struct ad_unit_prefs *p, const char *spec, struct ad_error *err);
/* The display unit of q under p (fine as in ad_unit_display when not overridden). */
const struct ad_unit *ad_unit_prefs_get(const struct ad_unit_prefs *p, enum ad_quantity q,
					int fine);

/*
 * Splits a column header into its base name and unit: "thrust_n" ->
 * "thrust" + N, "Force (lbf)" -> "Force" + lbf, "t[ms]" -> "t" + ms,
 * "time_s" -> "time" + s; a header that is itself a unit or a logger's
 * unit word ("millis", "micros", "grams", "lbs", "N") -> "" + that unit.
 * *unit is NULL when the header names no known unit (base is then the
 * whole header, or the part before a bracket). Returns *unit.
 */
const struct ad_unit *ad_unit_split_column(const char *header, char *base, size_t bsize,
					   const struct ad_unit **unit);

#endif
