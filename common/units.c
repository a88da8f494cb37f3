/*
 * units.c - the unit table (common/units.h). Every factor is an exact
 * definition or a product of exact definitions (NIST SP 811, 2008,
 * appendix B): tests/unit/test_units.c checks each against the value
 * printed there.
 */
#include "common/units.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "common/util.h"

static const char *const quantity_names[AD_Q_COUNT] = {
	"force", "time", "angle", "length", "mass", "pressure", "temperature",
};

/*
 * The units. The common ones are listed in messages in this order; the
 * SI unit of a quantity is the one with factor 1 and no offset.
 */
static const struct ad_unit units[] = {
	{ "N", AD_Q_FORCE, 1.0, 0, "newton", 1 },
	{ "kN", AD_Q_FORCE, 1e3, 0, "kilonewton", 1 },
	{ "mN", AD_Q_FORCE, 1e-3, 0, "millinewton", 0 },
	{ "lbf", AD_Q_FORCE, AD_LBF_N, 0, "pound-force", 1 },
	{ "kgf", AD_Q_FORCE, AD_KGF_N, 0, "kilogram-force", 1 },
	{ "gf", AD_Q_FORCE, AD_GF_N, 0, "gram-force", 1 },
	{ "ozf", AD_Q_FORCE, AD_LBF_N / 16.0, 0, "ounce-force", 0 },

	{ "s", AD_Q_TIME, 1.0, 0, "second", 1 },
	{ "ms", AD_Q_TIME, 1e-3, 0, "millisecond", 1 },
	{ "us", AD_Q_TIME, 1e-6, 0, "microsecond", 1 },
	{ "ns", AD_Q_TIME, 1e-9, 0, "nanosecond", 0 },
	{ "min", AD_Q_TIME, 60.0, 0, "minute", 0 },
	{ "h", AD_Q_TIME, 3600.0, 0, "hour", 0 },

	{ "deg", AD_Q_ANGLE, AD_DEG_RAD, 0, "degree", 1 },
	{ "rad", AD_Q_ANGLE, 1.0, 0, "radian", 1 },
	{ "mrad", AD_Q_ANGLE, 1e-3, 0, "milliradian", 0 },

	{ "m", AD_Q_LENGTH, 1.0, 0, "metre", 1 },
	{ "mm", AD_Q_LENGTH, 1e-3, 0, "millimetre", 1 },
	{ "cm", AD_Q_LENGTH, 1e-2, 0, "centimetre", 0 },
	{ "km", AD_Q_LENGTH, 1e3, 0, "kilometre", 0 },
	{ "in", AD_Q_LENGTH, AD_IN_M, 0, "inch", 1 },
	{ "ft", AD_Q_LENGTH, AD_FT_M, 0, "foot", 1 },

	{ "kg", AD_Q_MASS, 1.0, 0, "kilogram", 1 },
	{ "g", AD_Q_MASS, 1e-3, 0, "gram", 1 },
	{ "mg", AD_Q_MASS, 1e-6, 0, "milligram", 0 },
	{ "lb", AD_Q_MASS, AD_LB_KG, 0, "pound", 1 },
	{ "oz", AD_Q_MASS, AD_OZ_KG, 0, "ounce", 1 },

	{ "Pa", AD_Q_PRESSURE, 1.0, 0, "pascal", 1 },
	{ "hPa", AD_Q_PRESSURE, 1e2, 0, "hectopascal", 0 },
	{ "kPa", AD_Q_PRESSURE, 1e3, 0, "kilopascal", 1 },
	{ "MPa", AD_Q_PRESSURE, 1e6, 0, "megapascal", 1 },
	{ "bar", AD_Q_PRESSURE, 1e5, 0, "bar", 1 },
	{ "mbar", AD_Q_PRESSURE, 1e2, 0, "millibar", 0 },
	{ "psi", AD_Q_PRESSURE, AD_PSI_PA, 0, "pound-force per square inch", 1 },
	{ "atm", AD_Q_PRESSURE, 101325.0, 0, "standard atmosphere", 0 },

	{ "K", AD_Q_TEMPERATURE, 1.0, 0, "kelvin", 1 },
	{ "degC", AD_Q_TEMPERATURE, 1.0, AD_ZERO_C_K, "degree Celsius", 1 },
	/* T/K = (t/degF + 459.67) * 5/9 (NIST SP 811 B.9) */
	{ "degF", AD_Q_TEMPERATURE, 5.0 / 9.0, 459.67 * 5.0 / 9.0, "degree Fahrenheit", 1 },
};

/*
 * Other spellings: plurals and the words loggers and spreadsheets put in
 * headers. header = 1: the alias may stand alone as a column header (a
 * bare "C" or "F" column is more likely a name than a temperature).
 */
static const struct {
	const char *alias, *symbol;
	int header;
} aliases[] = {
	{ "newton", "N", 1 }, { "newtons", "N", 1 },
	{ "sec", "s", 1 }, { "secs", "s", 1 }, { "second", "s", 1 }, { "seconds", "s", 1 },
	{ "millis", "ms", 1 }, { "msec", "ms", 1 }, { "milliseconds", "ms", 1 },
	{ "micros", "us", 1 }, { "usec", "us", 1 }, { "microseconds", "us", 1 },
	{ "\xc2\xb5s", "us", 1 }, { "\xce\xbcs", "us", 1 },	/* micro sign, Greek mu */
	{ "degree", "deg", 1 }, { "degrees", "deg", 1 }, { "\xc2\xb0", "deg", 1 },
	{ "radian", "rad", 1 }, { "radians", "rad", 1 },
	{ "inch", "in", 1 }, { "inches", "in", 1 }, { "\"", "in", 0 },
	{ "foot", "ft", 1 }, { "feet", "ft", 1 },
	{ "gram", "g", 1 }, { "grams", "g", 1 },
	{ "kilogram", "kg", 1 }, { "kilograms", "kg", 1 }, { "kgs", "kg", 1 },
	{ "lbs", "lb", 1 }, { "pound", "lb", 1 }, { "pounds", "lb", 1 },
	{ "ounce", "oz", 1 }, { "ounces", "oz", 1 },
	{ "C", "degC", 0 }, { "\xc2\xb0" "C", "degC", 1 }, { "celsius", "degC", 1 },
	{ "F", "degF", 0 }, { "\xc2\xb0" "F", "degF", 1 }, { "fahrenheit", "degF", 1 },
	{ "kelvin", "K", 1 },
};

/* The display units of each system: coarse and fine. */
static const char *const display[AD_Q_COUNT][2][2] = {
	[AD_Q_FORCE] = { { "N", "N" }, { "lbf", "lbf" } },
	[AD_Q_TIME] = { { "s", "s" }, { "s", "s" } },
	[AD_Q_ANGLE] = { { "deg", "deg" }, { "deg", "deg" } },
	[AD_Q_LENGTH] = { { "m", "mm" }, { "ft", "in" } },
	[AD_Q_MASS] = { { "kg", "g" }, { "lb", "oz" } },
	[AD_Q_PRESSURE] = { { "kPa", "kPa" }, { "psi", "psi" } },
	[AD_Q_TEMPERATURE] = { { "degC", "degC" }, { "degF", "degF" } },
};

const char *ad_quantity_name(enum ad_quantity q)
{
	return q >= 0 && q < AD_Q_COUNT ? quantity_names[q] : NULL;
}

enum ad_quantity ad_quantity_from_name(const char *name)
{
	for (int q = 0; name && q < AD_Q_COUNT; q++)
		if (strcasecmp(name, quantity_names[q]) == 0)
			return (enum ad_quantity)q;
	return AD_Q_ANY;
}

const struct ad_unit *ad_unit_at(size_t i)
{
	return i < AD_ARRAY_SIZE(units) ? &units[i] : NULL;
}

static const struct ad_unit *by_symbol(const char *sym)
{
	for (size_t i = 0; i < AD_ARRAY_SIZE(units); i++)
		if (strcmp(units[i].symbol, sym) == 0)
			return &units[i];
	return NULL;
}

const struct ad_unit *ad_unit_si(enum ad_quantity q)
{
	for (size_t i = 0; i < AD_ARRAY_SIZE(units); i++)
		if (units[i].quantity == q && units[i].factor == 1.0 && units[i].offset == 0)
			return &units[i];
	return NULL;
}

static int of(const struct ad_unit *u, enum ad_quantity q)
{
	return u && (q == AD_Q_ANY || u->quantity == q);
}

/*
 * Exact symbol or alias first; then the case-insensitive spellings, taken
 * only when they name one unit ("KN" is kN, but "MBAR" could not be told
 * from an "Mbar" if the table had one). header_only: only the aliases a
 * column header may consist of.
 */
static const struct ad_unit *find(const char *s, enum ad_quantity q, int header_only)
{
	const struct ad_unit *hit = NULL;

	if (!s || !*s)
		return NULL;
	for (size_t i = 0; i < AD_ARRAY_SIZE(units); i++)
		if (strcmp(units[i].symbol, s) == 0 && of(&units[i], q))
			return &units[i];
	for (size_t i = 0; i < AD_ARRAY_SIZE(aliases); i++)
		if (strcmp(aliases[i].alias, s) == 0 && (!header_only || aliases[i].header) &&
		    of(by_symbol(aliases[i].symbol), q))
			return by_symbol(aliases[i].symbol);
	for (size_t i = 0; i < AD_ARRAY_SIZE(units); i++)
		if (strcasecmp(units[i].symbol, s) == 0 && of(&units[i], q)) {
			if (hit && hit != &units[i])
				return NULL;
			hit = &units[i];
		}
	for (size_t i = 0; i < AD_ARRAY_SIZE(aliases); i++) {
		const struct ad_unit *u = by_symbol(aliases[i].symbol);
		if (strcasecmp(aliases[i].alias, s) == 0 && of(u, q) &&
		    (!header_only || aliases[i].header)) {
			if (hit && hit != u)
				return NULL;
			hit = u;
		}
	}
	return hit;
}

const struct ad_unit *ad_unit_find(const char *s, enum ad_quantity q)
{
	return find(s, q, 0);
}

const char *ad_unit_list(enum ad_quantity q, const char *sep, char *buf, size_t size)
{
	size_t len = 0;

	if (size)
		buf[0] = '\0';
	for (size_t i = 0; i < AD_ARRAY_SIZE(units) && len < size; i++) {
		if (units[i].quantity != q || !units[i].common)
			continue;
		int w = snprintf(buf + len, size - len, "%s%s", len ? sep : "", units[i].symbol);
		if (w < 0)
			break;
		len += (size_t)w;
	}
	return buf;
}

int ad_unit_force_factor(const struct ad_unit *u, double *n_per_unit)
{
	if (u && u->quantity == AD_Q_FORCE) {
		*n_per_unit = u->factor;
		return 0;
	}
	if (u && u->quantity == AD_Q_MASS) {
		*n_per_unit = u->factor * AD_G0;
		return 0;
	}
	return AD_ERR_ARG;
}

/* Length of the decimal number at s (no hex, inf, nan); 0 if none. */
static size_t number_prefix(const char *s)
{
	const char *p = s;
	int digits = 0;

	if (*p == '+' || *p == '-')
		p++;
	while (isdigit((unsigned char)*p)) {
		p++;
		digits = 1;
	}
	if (*p == '.') {
		p++;
		while (isdigit((unsigned char)*p)) {
			p++;
			digits = 1;
		}
	}
	if (!digits)
		return 0;
	if (*p == 'e' || *p == 'E') {
		const char *q = p + 1;
		if (*q == '+' || *q == '-')
			q++;
		if (isdigit((unsigned char)*q)) {
			while (isdigit((unsigned char)*q))
				q++;
			p = q;
		}
	}
	return (size_t)(p - s);
}

int ad_unit_parse_value(const char *text, enum ad_quantity q,
			const struct ad_unit *default_unit, double *si,
			const struct ad_unit **unit, struct ad_error *err)
{
	char num[64], rest[64], list[128];
	const char *p = text, *qn = ad_quantity_name(q);
	const struct ad_unit *u;
	size_t n;
	double v, f;

	if (!qn)
		return ad_error_set(err, AD_ERR_ARG, "no such quantity");
	ad_unit_list(q, ", ", list, sizeof(list));
	while (p && isspace((unsigned char)*p))
		p++;
	n = p ? number_prefix(p) : 0;
	if (n == 0 || n >= sizeof(num))
		return ad_error_set(err, AD_ERR_ARG,
				    "'%s': expected a %s, a number with an optional unit (%s)",
				    text ? text : "", qn, list);
	memcpy(num, p, n);
	num[n] = '\0';
	errno = 0;
	v = strtod(num, NULL);
	if (errno == ERANGE || !isfinite(v))
		return ad_error_set(err, AD_ERR_ARG, "'%s': the number is out of range", text);
	if (ad_strlcpy(rest, p + n, sizeof(rest)) >= sizeof(rest))
		return ad_error_set(err, AD_ERR_ARG, "'%s': unknown %s unit (%s)", text, qn, list);
	char *us = ad_strtrim(rest);
	if (!*us) {
		if (!default_unit)
			return ad_error_set(err, AD_ERR_ARG, "'%s': give the %s's unit (%s)",
					    text, qn, list);
		u = default_unit;
	} else if (!(u = ad_unit_find(us, q)) &&
		   !(q == AD_Q_FORCE && (u = ad_unit_find(us, AD_Q_MASS)))) {
		const struct ad_unit *other = ad_unit_find(us, AD_Q_ANY);
		if (other)
			return ad_error_set(err, AD_ERR_ARG, "'%s': %s is a %s unit, not a %s unit (%s)",
					    text, other->symbol, ad_quantity_name(other->quantity),
					    qn, list);
		return ad_error_set(err, AD_ERR_ARG, "'%s': unknown %s unit '%s' (%s)", text, qn,
				    us, list);
	}
	if (q == AD_Q_FORCE && ad_unit_force_factor(u, &f) == 0)
		*si = v * f;
	else
		*si = ad_unit_to_si(u, v);
	if (!isfinite(*si))
		return ad_error_set(err, AD_ERR_ARG, "'%s': the number is out of range", text);
	if (unit)
		*unit = u;
	return 0;
}

int ad_unit_system_parse(const char *s, enum ad_unit_system *sys)
{
	if (s && strcasecmp(s, "si") == 0)
		*sys = AD_UNITS_SI;
	else if (s && strcasecmp(s, "us") == 0)
		*sys = AD_UNITS_US;
	else
		return AD_ERR_ARG;
	return 0;
}

const struct ad_unit *ad_unit_display(enum ad_quantity q, enum ad_unit_system sys, int fine)
{
	if (q < 0 || q >= AD_Q_COUNT || (sys != AD_UNITS_SI && sys != AD_UNITS_US))
		return NULL;
	return by_symbol(display[q][sys][fine ? 1 : 0]);
}

void ad_unit_prefs_init(struct ad_unit_prefs *p, enum ad_unit_system sys)
{
	memset(p, 0, sizeof(*p));
	p->system = sys;
}

int ad_unit_prefs_parse(struct ad_unit_prefs *p, const char *spec, struct ad_error *err)
{
	char buf[256], *save = NULL, *tok;

	if (!spec || ad_strlcpy(buf, spec, sizeof(buf)) >= sizeof(buf))
		return ad_error_set(err, AD_ERR_ARG, "--units: expected si, us or QUANTITY=UNIT");
	for (tok = strtok_r(buf, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
		char *t = ad_strtrim(tok), *eq = strchr(t, '=');
		enum ad_unit_system sys;
		if (!eq) {
			if (ad_unit_system_parse(t, &sys) != 0)
				return ad_error_set(err, AD_ERR_ARG,
						    "--units: expected si, us or QUANTITY=UNIT, got '%s'", t);
			p->system = sys;
			continue;
		}
		*eq = '\0';
		enum ad_quantity q = ad_quantity_from_name(ad_strtrim(t));
		const char *us = ad_strtrim(eq + 1);
		const struct ad_unit *u;
		if (q == AD_Q_ANY)
			return ad_error_set(err, AD_ERR_ARG,
					    "--units: unknown quantity '%s' (force, time, angle, length, mass, pressure, temperature)",
					    ad_strtrim(t));
		if (!(u = ad_unit_find(us, q))) {
			char list[128];
			return ad_error_set(err, AD_ERR_ARG, "--units: '%s' is not a %s unit (%s)",
					    us, ad_quantity_name(q),
					    ad_unit_list(q, ", ", list, sizeof(list)));
		}
		p->unit[q] = u;
	}
	return 0;
}

const struct ad_unit *ad_unit_prefs_get(const struct ad_unit_prefs *p, enum ad_quantity q,
					int fine)
{
	if (q < 0 || q >= AD_Q_COUNT)
		return NULL;
	return p->unit[q] ? p->unit[q] : ad_unit_display(q, p->system, fine);
}

/*
 * Whether a header that is just the unit word u names a column in that
 * unit: the aliases marked header, and the symbols loggers write alone
 * (not "h", "m", "in" or "K", which are more often names than units).
 */
static int whole_header_unit(const char *u, const struct ad_unit *unit)
{
	static const char *const symbols[] = {
		"N", "kN", "mN", "lbf", "kgf", "gf", "ozf", "s", "ms", "us",
		"kg", "g", "lb", "oz", "Pa", "kPa", "MPa", "psi", "bar", "deg", "rad",
	};
	for (size_t i = 0; i < AD_ARRAY_SIZE(symbols); i++)
		if (strcasecmp(u, symbols[i]) == 0)
			return strcmp(unit->symbol, symbols[i]) == 0 ||
			       strcasecmp(unit->symbol, symbols[i]) == 0;
	for (size_t i = 0; i < AD_ARRAY_SIZE(aliases); i++)
		if (aliases[i].header && strcasecmp(u, aliases[i].alias) == 0)
			return 1;
	return 0;
}

/* Copies [s, s + n) trimmed into dst (size dsize). */
static void copy_trimmed(char *dst, size_t dsize, const char *s, size_t n)
{
	char tmp[256];

	if (n >= sizeof(tmp))
		n = sizeof(tmp) - 1;
	memcpy(tmp, s, n);
	tmp[n] = '\0';
	ad_strlcpy(dst, ad_strtrim(tmp), dsize);
}

const struct ad_unit *ad_unit_split_column(const char *header, char *base, size_t bsize,
					   const struct ad_unit **unit)
{
	size_t n = strlen(header);
	char u[64];
	const char *open, *us;

	*unit = NULL;
	copy_trimmed(base, bsize, header, n);
	/* "Force (N)", "t[ms]" */
	if (n >= 3 && (header[n - 1] == ')' || header[n - 1] == ']')) {
		char opench = header[n - 1] == ')' ? '(' : '[';
		if ((open = strrchr(header, opench))) {
			copy_trimmed(u, sizeof(u), open + 1, (size_t)(header + n - 1 - (open + 1)));
			copy_trimmed(base, bsize, header, (size_t)(open - header));
			*unit = find(u, AD_Q_ANY, 0);
			return *unit;
		}
	}
	/* "millis", "grams", "N": the header is the unit */
	copy_trimmed(u, sizeof(u), header, n);
	if ((*unit = find(u, AD_Q_ANY, 1)) && whole_header_unit(u, *unit)) {
		base[0] = '\0';
		return *unit;
	}
	*unit = NULL;
	/* "thrust_n", "time_s", "force_lbf" */
	open = strrchr(header, '_');
	if (open && open[1]) {
		us = open + 1;
		if ((*unit = find(us, AD_Q_ANY, 0)))
			copy_trimmed(base, bsize, header, (size_t)(open - header));
	}
	return *unit;
}
