/*
 * store_fields.c - what a record may hold, without SQL: the one table of
 * settable fields per record kind (STYLE.md §9: type, bounds, unit
 * conversion, help) that drives the records files, `db add-*` and
 * `db edit`; the checks every record passes before it is written (names,
 * dates, numbers within their field's bounds, propellant <= total mass);
 * manufacturer names and common names.
 */
#include "analysis/db/store_records_int.h"

#include <ctype.h>
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <string.h>
#include <strings.h>

#include "common/units.h"
#include "common/util.h"

enum field_type {
	F_REAL,
	F_TEXT,		/* free text */
	F_NAME,		/* a name: store_name_check */
	F_DATE,		/* an ISO 8601 date: store_date_check */
};

struct field {
	const char *key;
	enum field_type type;
	size_t offset;
	size_t size;		/* text capacity */
	double min, max;	/* bounds of the stored value */
	const char *unit;	/* the key's unit (common/units.h), NULL: the member's own */
	const char *stored;	/* the member's unit when not SI (degC), else NULL */
	const char *help;
};

#define R(k, st, m, lo, hi, h) { k, F_REAL, offsetof(struct st, m), 0, lo, hi, NULL, NULL, h }
#define RC(k, st, m, lo, hi, u, h) { k, F_REAL, offsetof(struct st, m), 0, lo, hi, u, NULL, h }
#define TX(ty, k, st, m, h) { k, ty, offsetof(struct st, m), sizeof(((struct st *)0)->m), 0, 0, NULL, NULL, h }
#define T(k, st, m, h) TX(F_TEXT, k, st, m, h)
#define N(k, st, m, h) TX(F_NAME, k, st, m, h)
#define D(k, st, m, h) TX(F_DATE, k, st, m, h)

static const struct field vehicle_fields[] = {
	N("name", store_vehicle, name, "unique name (may not begin with #)"),
	T("owner", store_vehicle, owner, "flier or builder"),
	R("diameter_m", store_vehicle, diameter_m, 1e-3, 10, "maximum body diameter, m"),
	RC("diameter_mm", store_vehicle, diameter_m, 1e-3, 10, "mm", "the same in mm"),
	RC("diameter_in", store_vehicle, diameter_m, 1e-3, 10, "in", "the same in inches"),
	R("length_m", store_vehicle, length_m, 1e-3, 100, "overall length, m"),
	RC("length_mm", store_vehicle, length_m, 1e-3, 100, "mm", "the same in mm"),
	RC("length_in", store_vehicle, length_m, 1e-3, 100, "in", "the same in inches"),
	R("empty_mass_kg", store_vehicle, empty_mass_kg, 1e-4, 1e4, "launch mass without motor, kg"),
	RC("empty_mass_g", store_vehicle, empty_mass_kg, 1e-4, 1e4, "g", "the same in g"),
	RC("empty_mass_lb", store_vehicle, empty_mass_kg, 1e-4, 1e4, "lb", "the same in lb"),
	RC("empty_mass_oz", store_vehicle, empty_mass_kg, 1e-4, 1e4, "oz", "the same in oz"),
	R("cg_m", store_vehicle, cg_m, 0, 100, "centre of gravity from the nose tip, m"),
	R("cp_m", store_vehicle, cp_m, 0, 100, "centre of pressure from the nose tip, m"),
	R("cd", store_vehicle, cd, 1e-3, 10, "drag coefficient (on the reference area)"),
	T("cd_source", store_vehicle, cd_source, "how Cd was obtained"),
	R("inertia_kgm2", store_vehicle, inertia_kgm2, 1e-9, 1e6, "I_L, longitudinal moment of inertia about the CG, kg m^2"),
	R("k1_m3", store_vehicle, k1_m3, -1e3, 1e3, "K1 = C1 / (rho V^2 / 2), m^3"),
	R("k2_m4", store_vehicle, k2_m4, -1e3, 1e3, "K2 = C2 / (rho V / 2), m^4"),
	T("stability_source", store_vehicle, stability_source, "where I_L, K1, K2 came from"),
	R("nozzle_cg_m", store_vehicle, nozzle_cg_m, 0, 100, "nozzle exit distance aft of the CG, m"),
	R("ref_area_m2", store_vehicle, ref_area_m2, 1e-8, 100, "reference area, m^2 (default: from diameter)"),
	R("ref_length_m", store_vehicle, ref_length_m, 1e-4, 100, "reference length, m (default: diameter)"),
	R("mount_diameter_m", store_vehicle, mount_diameter_m, 1e-3, 10, "motor-mount diameter, m"),
	RC("mount_diameter_mm", store_vehicle, mount_diameter_m, 1e-3, 10, "mm", "the same in mm"),
	R("mount_length_m", store_vehicle, mount_length_m, 1e-3, 100, "motor-mount length, m"),
	R("guide_length_m", store_vehicle, guide_length_m, 1e-2, 100, "launch rod or rail length, m"),
	T("note", store_vehicle, note, "free text"),
};

static const struct field motor_fields[] = {
	N("manufacturer", store_motor, manufacturer, "full name, AeroTech"),
	T("manufacturer_abbrev", store_motor, manufacturer_abbrev, "abbreviation in .eng files, AT"),
	N("designation", store_motor, designation, "I65W (may not begin with #)"),
	N("common_name", store_motor, common_name, "I65"),
	T("impulse_class", store_motor, impulse_class, "NAR class letter"),
	R("diameter_mm", store_motor, diameter_mm, 1, 1000, "motor diameter, mm"),
	R("length_mm", store_motor, length_mm, 1, 10000, "motor length, mm"),
	T("delays", store_motor, delays, "available delays, 5-10-15 or P"),
	R("prop_mass_kg", store_motor, prop_mass_kg, 1e-5, 1e4, "propellant mass, kg"),
	RC("prop_mass_g", store_motor, prop_mass_kg, 1e-5, 1e4, "g", "the same in g"),
	R("total_mass_kg", store_motor, total_mass_kg, 1e-5, 1e4, "loaded motor mass, kg"),
	RC("total_mass_g", store_motor, total_mass_kg, 1e-5, 1e4, "g", "the same in g"),
	T("type", store_motor, type, "SU, reload or hybrid"),
	T("source", store_motor, source, "measured, cert, mfr or user"),
	T("cert_org", store_motor, cert_org, "certifying body"),
	T("case_info", store_motor, case_info, "case"),
	T("prop_info", store_motor, prop_info, "propellant"),
	R("total_impulse_ns", store_motor, total_impulse_ns, 1e-3, 1e8, "stated total impulse, N s"),
	R("burn_time_s", store_motor, burn_time_s, 1e-3, 1e3, "stated burn time, s"),
	R("average_thrust_n", store_motor, average_thrust_n, 1e-3, 1e7, "stated average thrust, N"),
	R("peak_thrust_n", store_motor, peak_thrust_n, 1e-3, 1e7, "stated peak thrust, N"),
	R("isp_s", store_motor, isp_s, 1, 1000, "stated specific impulse, s"),
	T("note", store_motor, note, "free text"),
};

static const struct field flight_fields[] = {
	T("vehicle", store_flight, vehicle_name, "vehicle name"),
	T("motor", store_flight, motor_name, "motor as flown, I65-15 (linked if it resolves)"),
	D("date", store_flight, date, "ISO 8601 date: 1991, 1991-08 or 1991-08-19 (time allowed)"),
	T("site", store_flight, site, "launch site"),
	R("site_altitude_m", store_flight, site_altitude_m, -500, 9000, "site altitude above sea level, m"),
	RC("site_altitude_ft", store_flight, site_altitude_m, -500, 9000, "ft", "the same in ft"),
	R("site_temperature_c", store_flight, site_temperature_c, -90, 60, "air temperature, deg C"),
	{ "site_temperature_f", F_REAL, offsetof(struct store_flight, site_temperature_c), 0, -90,
	  60, "degF", "degC", "the same in deg F" },
	R("delay_s", store_flight, delay_s, 0, 100, "ejection delay used, s"),
	R("liftoff_mass_kg", store_flight, liftoff_mass_kg, 1e-4, 1e5, "liftoff mass with motor, kg"),
	RC("liftoff_mass_lb", store_flight, liftoff_mass_kg, 1e-4, 1e5, "lb", "the same in lb"),
	R("diameter_m", store_flight, diameter_m, 1e-3, 10, "diameter as flown, m"),
	RC("diameter_in", store_flight, diameter_m, 1e-3, 10, "in", "the same in inches"),
	R("length_m", store_flight, length_m, 1e-3, 100, "length as flown, m"),
	RC("length_in", store_flight, length_m, 1e-3, 100, "in", "the same in inches"),
	R("apogee_m", store_flight, apogee_m, 0, 2e5, "apogee above the site, m"),
	RC("apogee_ft", store_flight, apogee_m, 0, 2e5, "ft", "the same in ft"),
	R("apogee_error_pct", store_flight, apogee_error_pct, 0, 100, "tracking error, percent"),
	T("apogee_method", store_flight, apogee_method, "tracked or altimeter"),
	T("source", store_flight, source, "where the record comes from"),
	T("note", store_flight, note, "free text"),
};

static const struct field *fields_of(enum store_record_kind kind, size_t *n)
{
	switch (kind) {
	case STORE_REC_VEHICLE:
		*n = AD_ARRAY_SIZE(vehicle_fields);
		return vehicle_fields;
	case STORE_REC_MOTOR:
		*n = AD_ARRAY_SIZE(motor_fields);
		return motor_fields;
	case STORE_REC_FLIGHT:
		*n = AD_ARRAY_SIZE(flight_fields);
		return flight_fields;
	case STORE_REC_TEST:
	case STORE_REC_BALANCE:
		break;
	}
	*n = 0;
	return NULL;
}

static const struct field *field_of(enum store_record_kind kind, const char *key)
{
	size_t n;
	const struct field *fl = fields_of(kind, &n);

	for (size_t i = 0; i < n; i++)
		if (strcmp(fl[i].key, key) == 0)
			return &fl[i];
	return NULL;
}

/* A number for field f from its text (empty: unknown, NAN), converted to SI and bounded. */
static int set_real(const struct field *f, double *dst, const char *value, int *converted,
		    struct ad_error *err)
{
	double v;

	while (isspace((unsigned char)*value))
		value++;
	if (!*value) {
		*dst = NAN;
		return 0;
	}
	if (ad_parse_double(value, &v) < 0)
		return ad_error_set(err, AD_ERR_FORMAT, "%s: expected a number, got '%s'", f->key,
				    value);
	if (f->unit) {
		/* through SI with the one unit table */
		const struct ad_unit *from = ad_unit_find(f->unit, AD_Q_ANY);
		const struct ad_unit *to = f->stored ? ad_unit_find(f->stored, AD_Q_ANY)
						     : ad_unit_si(from->quantity);
		v = ad_unit_from_si(to, ad_unit_to_si(from, v));
	}
	if (!(v >= f->min && v <= f->max))
		return ad_error_set(err, AD_ERR_RANGE,
				    "%s: %s is out of range (%g .. %g in SI units)", f->key, value,
				    f->min, f->max);
	*dst = v;
	if (converted)
		*converted = f->unit != NULL;
	return 0;
}

int store_record_set(enum store_record_kind kind, void *rec, const char *key,
		     const char *value, int *converted, struct ad_error *err)
{
	const struct field *f = field_of(kind, key);
	char *dst;
	int rc;

	if (converted)
		*converted = 0;
	if (!f)
		return ad_error_set(err, AD_ERR_NOTFOUND, "unknown key '%s' (see aerodaq db keys)",
				    key);
	dst = (char *)rec + f->offset;
	if (f->type == F_REAL)
		return set_real(f, (double *)(void *)dst, value, converted, err);
	if (ad_strlcpy(dst, value, f->size) >= f->size)
		return ad_error_set(err, AD_ERR_RANGE, "%s: at most %zu characters, got %zu", key,
				    f->size - 1, strlen(value));
	{
		char *t = ad_strtrim(dst);	/* leading blanks too: " #5" is "#5" */
		memmove(dst, t, strlen(t) + 1);
	}
	if (f->type == F_NAME && dst[0] && (rc = store_name_check(key, dst, err)) < 0)
		return rc;
	if (f->type == F_DATE && dst[0] && (rc = store_date_check(dst, err)) < 0) {
		ad_error_prefix(err, "%s", key);
		return rc;
	}
	return 0;
}

long store_record_member(enum store_record_kind kind, const char *key)
{
	const struct field *f = field_of(kind, key);

	return f ? (long)f->offset : -1;
}

const char *store_record_key(enum store_record_kind kind, size_t i, const char **help)
{
	size_t n;
	const struct field *fl = fields_of(kind, &n);

	if (i >= n)
		return NULL;
	if (help)
		*help = fl[i].help;
	return fl[i].key;
}

/* ---- checks before a record is written ------------------------------ */

/* Length of the UTF-8 sequence at s (RFC 3629: no overlongs, no surrogates), 0 if invalid. */
static size_t utf8_len(const unsigned char *s)
{
	size_t n = s[0] < 0x80 ? 1 : s[0] >= 0xC2 && s[0] <= 0xDF ? 2
				    : s[0] >= 0xE0 && s[0] <= 0xEF ? 3
				    : s[0] >= 0xF0 && s[0] <= 0xF4 ? 4 : 0;

	for (size_t i = 1; i < n; i++)
		if ((s[i] & 0xC0) != 0x80)
			return 0;
	if ((n == 3 && s[0] == 0xE0 && s[1] < 0xA0) || (n == 3 && s[0] == 0xED && s[1] >= 0xA0) ||
	    (n == 4 && s[0] == 0xF0 && s[1] < 0x90) || (n == 4 && s[0] == 0xF4 && s[1] >= 0x90))
		return 0;
	return n;
}

int store_utf8_valid(const char *text, size_t n)
{
	const unsigned char *s = (const unsigned char *)text, *end = s + n;

	while (s < end) {
		size_t k = (size_t)(end - s) >= 4 || *s < 0x80 ? utf8_len(s) : 0;
		if (!k && (size_t)(end - s) < 4) {
			/* a sequence near the end: check it against a padded copy */
			unsigned char tail[5] = { 0 };
			memcpy(tail, s, (size_t)(end - s));
			k = utf8_len(tail);
			if (k > (size_t)(end - s))
				k = 0;
		}
		if (!k)
			return 0;
		s += k;
	}
	return 1;
}

int store_name_check(const char *what, const char *name, struct ad_error *err)
{
	const unsigned char *s = (const unsigned char *)name;

	if (!name[0])
		return ad_error_set(err, AD_ERR_ARG, "%s: empty", what);
	if (isspace((unsigned char)name[0]) || isspace((unsigned char)name[strlen(name) - 1]))
		return ad_error_set(err, AD_ERR_ARG, "%s '%s': a name may not begin or end with a blank",
				    what, name);
	if (name[0] == '#')
		return ad_error_set(err, AD_ERR_ARG,
				    "%s '%s': a name may not begin with '#' (that is how ids are "
				    "written: #ID)",
				    what, name);
	while (*s) {
		size_t n = utf8_len(s);
		if (!n)
			return ad_error_set(err, AD_ERR_ARG, "%s: byte 0x%02x at %zu is not UTF-8",
					    what, *s, (size_t)(s - (const unsigned char *)name) + 1);
		if (*s < 0x20 || *s == 0x7f)
			return ad_error_set(err, AD_ERR_ARG,
					    "%s: a control character (0x%02x) at %zu", what, *s,
					    (size_t)(s - (const unsigned char *)name) + 1);
		s += n;
	}
	return 0;
}

/* Reads exactly n digits at *s into *v; advances *s. */
static int digits(const char **s, int n, int *v)
{
	*v = 0;
	for (int i = 0; i < n; i++, (*s)++) {
		if (!isdigit((unsigned char)**s))
			return -1;
		*v = 10 * *v + (**s - '0');
	}
	return 0;
}

static int days_in_month(int y, int m)
{
	static const int d[] = { 31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31 };
	int leap = (y % 4 == 0 && y % 100 != 0) || y % 400 == 0;

	return m == 2 && leap ? 29 : d[m - 1];
}

/* "THH:MM[:SS[.fff]][Z|+HH:MM]" after a date (ISO 8601-1:2019, 5.3 and 5.4). */
static int time_ok(const char *s)
{
	int h, mi, sec = 0, oh, om;

	if ((*s != 'T' && *s != ' ') || (s++, digits(&s, 2, &h)) < 0 || *s++ != ':' ||
	    digits(&s, 2, &mi) < 0 || h > 23 || mi > 59)
		return 0;
	if (*s == ':' && ((s++, digits(&s, 2, &sec)) < 0 || sec > 60))
		return 0;
	if (*s == '.') {
		s++;
		if (!isdigit((unsigned char)*s))
			return 0;
		while (isdigit((unsigned char)*s))
			s++;
	}
	if (*s == 'Z')
		return s[1] == '\0';
	if (*s == '+' || *s == '-')
		return (s++, digits(&s, 2, &oh)) == 0 && *s++ == ':' && digits(&s, 2, &om) == 0 &&
		       oh <= 14 && om <= 59 && *s == '\0';
	return *s == '\0';
}

int store_date_check(const char *date, struct ad_error *err)
{
	const char *s = date;
	int y, m = 1, d = 1, ok = digits(&s, 4, &y) == 0;

	if (ok && *s == '-') {
		s++;
		ok = digits(&s, 2, &m) == 0 && m >= 1 && m <= 12;
		if (ok && *s == '-') {
			s++;
			ok = digits(&s, 2, &d) == 0 && d >= 1 && d <= days_in_month(y, m);
			if (ok && *s)
				ok = time_ok(s);
		} else if (ok) {
			ok = *s == '\0';
		}
	} else if (ok) {
		ok = *s == '\0';
	}
	if (!ok)
		return ad_error_set(err, AD_ERR_FORMAT,
				    "expected an ISO 8601 date (1991, 1991-08, 1991-08-19 or "
				    "1991-08-19T14:30), got '%s'",
				    date);
	return 0;
}

static const char *const source_names[] = { "measured", "cert", "mfr", "user" };

int store_source_check(const char *src, struct ad_error *err)
{
	for (size_t i = 0; i < AD_ARRAY_SIZE(source_names); i++)
		if (strcmp(src, source_names[i]) == 0)
			return 0;
	return ad_error_set(err, AD_ERR_ARG,
			    "motor source '%s': expected measured, cert, mfr or user", src);
}

/* The rules between a motor's fields. */
static int motor_rules(const struct store_motor *m, struct ad_error *err)
{
	int rc;

	if (!m->manufacturer[0] || !m->designation[0])
		return ad_error_set(err, AD_ERR_ARG, "a motor needs a manufacturer and a designation");
	if ((rc = store_source_check(m->source, err)) < 0)
		return rc;
	if (m->type[0] && strcmp(m->type, "SU") && strcmp(m->type, "reload") &&
	    strcmp(m->type, "hybrid"))
		return ad_error_set(err, AD_ERR_ARG,
				    "motor %s %s: type '%s': expected SU, reload or hybrid",
				    m->manufacturer, m->designation, m->type);
	/* the .eng reader's rule (common/format/motor.h) */
	if (m->prop_mass_kg > m->total_mass_kg)
		return ad_error_set(err, AD_ERR_RANGE,
				    "motor %s %s: propellant mass %g kg exceeds the total mass %g kg",
				    m->manufacturer, m->designation, m->prop_mass_kg,
				    m->total_mass_kg);
	return 0;
}

int store_record_validate(enum store_record_kind kind, const void *rec, struct ad_error *err)
{
	size_t n;
	const struct field *fl = fields_of(kind, &n);
	const char *base = rec;
	int rc;

	for (size_t i = 0; i < n; i++) {
		const struct field *f = &fl[i];
		const char *m = base + f->offset;
		if (f->type == F_REAL) {
			double v = *(const double *)(const void *)m;
			if (!isnan(v) && !(v >= f->min && v <= f->max))
				return ad_error_set(err, AD_ERR_RANGE,
						    "%s: %g is out of range (%g .. %g)",
						    f->key, v, f->min, f->max);
		} else if (f->type == F_NAME && (m[0] || kind == STORE_REC_VEHICLE)) {
			if ((rc = store_name_check(f->key, m, err)) < 0)
				return rc;
		} else if (f->type == F_DATE && m[0] && (rc = store_date_check(m, err)) < 0) {
			ad_error_prefix(err, "%s", f->key);
			return rc;
		}
	}
	if (kind == STORE_REC_MOTOR)
		return motor_rules(rec, err);
	return 0;
}

/* ---- names ----------------------------------------------------------- */

/*
 * Manufacturer abbreviations of RASP .eng headers as ThrustCurve.org
 * writes them, and the spellings fliers use, mapped to ThrustCurve's
 * full names (the names thrustcurve-db stores).
 */
static const struct {
	const char *abbrev, *full;
} manufacturers[] = {
	{ "A", "Apogee Components" },	{ "Apogee", "Apogee Components" },
	{ "AT", "AeroTech" },		{ "Aerotech/ISP", "AeroTech" },
	{ "ISP", "AeroTech" },		{ "AMW", "Animal Motor Works" },
	{ "CTI", "Cesaroni Technology" }, { "Cesaroni", "Cesaroni Technology" },
	{ "CT", "Contrail Rockets" },	{ "Contrail", "Contrail Rockets" },
	{ "E", "Estes Industries" },	{ "ES", "Estes Industries" },
	{ "Estes", "Estes Industries" }, { "EM", "Ellis Mountain" },
	{ "Ellis", "Ellis Mountain" },	{ "GR", "Gorilla Rocket Motors" },
	{ "Gorilla", "Gorilla Rocket Motors" }, { "HT", "Hypertek" },
	{ "KBA", "Kosdon by AeroTech" }, { "KOS", "Kosdon TRM" },
	{ "Kosdon", "Kosdon TRM" },	{ "LOKI", "Loki Research" },
	{ "PML", "Public Missiles, Ltd." }, { "Q", "Quest Aerospace" },
	{ "Quest", "Quest Aerospace" },	{ "RATT", "R.A.T.T. Works" },
	{ "RR", "Roadrunner Rocketry" }, { "Roadrunner", "Roadrunner Rocketry" },
	{ "RV", "Rocketvision Flight-Star" }, { "SCR", "Southern Cross Rocketry" },
	{ "SkyR", "Sky Ripper Systems" }, { "WCH", "West Coast Hybrids" },
	{ "Klima", "Raketenmodellbau Klima" }, { "TSP", "Piotr Tendera Rocket Motors" },
	{ "PP", "Propulsion Polymers" }, { "Alpha", "Alpha Hybrids" },
};

const char *store_manufacturer_alias(const char *abbrev)
{
	for (size_t i = 0; i < AD_ARRAY_SIZE(manufacturers); i++)
		if (strcasecmp(abbrev, manufacturers[i].abbrev) == 0)
			return manufacturers[i].full;
	return NULL;
}

const char *store_manufacturer_abbrev(const char *full)
{
	for (size_t i = 0; i < AD_ARRAY_SIZE(manufacturers); i++)
		if (strcasecmp(full, manufacturers[i].full) == 0)
			return manufacturers[i].abbrev;
	return NULL;
}

/*
 * Common name from a designation: the impulse class (with an optional
 * 1/2, 1/4, 1/8 prefix) followed by the average thrust digits, found
 * anywhere in the string: "HP-I65W" -> "I65", "1596K500-18A" -> "K500",
 * "1/4A2" -> "1/4A2".
 */
void store_common_name(const char *designation, char *out, size_t size)
{
	const char *s = designation;

	out[0] = '\0';
	for (size_t i = 0; s[i]; i++) {
		char c = s[i];
		size_t j = i + 1, start = i;
		if (c < 'A' || c > 'Z' || !isdigit((unsigned char)s[j]))
			continue;
		/* a letter glued to a preceding letter is a prefix, not a class ("HP") */
		if (i > 0 && isalpha((unsigned char)s[i - 1]))
			continue;
		if (i >= 3 && s[i - 3] == '1' && s[i - 2] == '/' &&
		    (s[i - 1] == '2' || s[i - 1] == '4' || s[i - 1] == '8'))
			start = i - 3;
		else if (i > 0 && isdigit((unsigned char)s[i - 1]) && c != 'A')
			start = i;	/* total-impulse prefix "1596K500": drop it */
		while (isdigit((unsigned char)s[j]))
			j++;
		if (j - start + 1 > size)
			return;
		memcpy(out, s + start, j - start);
		out[j - start] = '\0';
		return;
	}
}

void store_class_of_common_name(const char *common, char *out, size_t size)
{
	size_t k = strcspn(common, "0123456789");

	out[0] = '\0';
	if (strncmp(common, "1/", 2) == 0 && strlen(common) > 3)
		k = 3 + strcspn(common + 3, "0123456789");
	if (k > 0 && k < size && common[k])
		memcpy(out, common, k), out[k] = '\0';
}
