/*
 * store_record.c - the record-level helpers of the store that need no
 * SQL: the one table of settable fields per record (STYLE.md §9: type,
 * bounds, unit conversion, help) that drives fixtures, `db add-vehicle`,
 * `db add-flight` and `db edit`; curve statistics; manufacturer names.
 */
#include "analysis/db/store.h"
#include "analysis/db/store_int.h"

#include <ctype.h>
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <string.h>
#include <strings.h>

#include "analysis/thrust.h"
#include "common/units.h"
#include "common/util.h"

enum field_type { F_REAL, F_TEXT };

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
#define T(k, st, m, h) { k, F_TEXT, offsetof(struct st, m), sizeof(((struct st *)0)->m), 0, 0, NULL, NULL, h }

static const struct field vehicle_fields[] = {
	T("name", store_vehicle, name, "unique name"),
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
	T("manufacturer", store_motor, manufacturer, "full name, AeroTech"),
	T("manufacturer_abbrev", store_motor, manufacturer_abbrev, "abbreviation in .eng files, AT"),
	T("designation", store_motor, designation, "I65W"),
	T("common_name", store_motor, common_name, "I65"),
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
	T("date", store_flight, date, "ISO 8601 date"),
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
	}
	*n = 0;
	return NULL;
}

int store_record_set(enum store_record_kind kind, void *rec, const char *key,
		     const char *value, int *converted, struct ad_error *err)
{
	size_t n;
	const struct field *fl = fields_of(kind, &n);
	char *base = rec;

	if (converted)
		*converted = 0;
	for (size_t i = 0; i < n; i++) {
		const struct field *f = &fl[i];
		double v;
		if (strcmp(f->key, key) != 0)
			continue;
		if (f->type == F_TEXT) {
			if (ad_strlcpy(base + f->offset, value, f->size) >= f->size)
				return ad_error_set(err, AD_ERR_RANGE,
						    "%s: at most %zu characters, got %zu", key,
						    f->size - 1, strlen(value));
			ad_strtrim(base + f->offset);
			return 0;
		}
		while (isspace((unsigned char)*value))
			value++;
		if (!*value) {	/* empty: unknown */
			*(double *)(void *)(base + f->offset) = NAN;
			return 0;
		}
		if (ad_parse_double(value, &v) < 0)
			return ad_error_set(err, AD_ERR_FORMAT, "%s: expected a number, got '%s'",
					    key, value);
		if (f->unit) {
			/* through SI with the one unit table */
			const struct ad_unit *from = ad_unit_find(f->unit, AD_Q_ANY);
			const struct ad_unit *to = f->stored ? ad_unit_find(f->stored, AD_Q_ANY)
							     : ad_unit_si(from->quantity);
			v = ad_unit_from_si(to, ad_unit_to_si(from, v));
		}
		if (v < f->min || v > f->max)
			return ad_error_set(err, AD_ERR_RANGE,
					    "%s: %s is out of range (%g .. %g in SI units)", key,
					    value, f->min, f->max);
		*(double *)(void *)(base + f->offset) = v;
		if (converted)
			*converted = f->unit != NULL;
		return 0;
	}
	return ad_error_set(err, AD_ERR_NOTFOUND, "unknown key '%s' (see aerodaq db keys)", key);
}

int store_vehicle_set(struct store_vehicle *v, const char *key, const char *value,
		      struct ad_error *err)
{
	return store_record_set(STORE_REC_VEHICLE, v, key, value, NULL, err);
}

int store_motor_set(struct store_motor *m, const char *key, const char *value,
		    struct ad_error *err)
{
	return store_record_set(STORE_REC_MOTOR, m, key, value, NULL, err);
}

int store_flight_set(struct store_flight *f, const char *key, const char *value,
		     struct ad_error *err)
{
	return store_record_set(STORE_REC_FLIGHT, f, key, value, NULL, err);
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

/* ---- curve statistics (reference/static-test.md) -------------------- */

/* Value of the piecewise-linear curve with (0,0) prepended at time t. */
static double curve_at(const double *t, const double *f, size_t n, double x)
{
	double t0 = 0, f0 = 0;

	for (size_t i = 0; i < n; i++) {
		if (x <= t[i]) {
			if (t[i] <= t0)
				return f[i];
			return f0 + (f[i] - f0) * (x - t0) / (t[i] - t0);
		}
		t0 = t[i];
		f0 = f[i];
	}
	return 0;
}

/* Integral of that curve over [a, b] (trapezoids, exact for the polyline). */
static double curve_integral(const double *t, const double *f, size_t n, double a, double b)
{
	double t0 = 0, f0 = 0, sum = 0;

	for (size_t i = 0; i < n; i++) {
		double lo = t0 > a ? t0 : a, hi = t[i] < b ? t[i] : b;
		if (hi > lo)
			sum += 0.5 * (curve_at(t, f, n, lo) + curve_at(t, f, n, hi)) * (hi - lo);
		t0 = t[i];
		f0 = f[i];
	}
	(void)f0;
	return sum;
}

void store_curve_stats(const double *t_s, const double *f_n, size_t n,
		       struct store_curve *c)
{
	double peak = 0, thr, t_ign = NAN, t_out = NAN, prev_t = 0, prev_f = 0;
	size_t last = 0;
	int found = 0;

	c->total_impulse_ns = c->window_impulse_ns = c->burn_time_s = NAN;
	c->average_thrust_n = c->peak_thrust_n = NAN;
	c->impulse_class[0] = '\0';
	if (n == 0)
		return;
	for (size_t i = 0; i < n; i++)
		if (f_n[i] > peak)
			peak = f_n[i];
	c->peak_thrust_n = peak;
	c->total_impulse_ns = curve_integral(t_s, f_n, n, 0, t_s[n - 1]);
	if (peak <= 0)
		return;
	/* Burn window: first rise above and last fall below 5 % of peak,
	 * interpolated between points (THRUST_BURN_FRACTION, thrust.h). */
	thr = THRUST_BURN_FRACTION * peak;
	for (size_t i = 0; i < n; i++) {
		if (f_n[i] >= thr) {
			if (!found) {
				t_ign = f_n[i] == prev_f ? t_s[i]
					: prev_t + (thr - prev_f) * (t_s[i] - prev_t) / (f_n[i] - prev_f);
				if (prev_f >= thr)
					t_ign = prev_t;
				found = 1;
			}
			last = i;
		}
		prev_t = t_s[i];
		prev_f = f_n[i];
	}
	if (last + 1 < n && f_n[last] != f_n[last + 1])
		t_out = t_s[last] + (f_n[last] - thr) * (t_s[last + 1] - t_s[last]) /
					(f_n[last] - f_n[last + 1]);
	else
		t_out = t_s[last];
	c->burn_time_s = t_out - t_ign;
	c->window_impulse_ns = curve_integral(t_s, f_n, n, t_ign, t_out);
	if (c->burn_time_s > 0)
		c->average_thrust_n = c->window_impulse_ns / c->burn_time_s;
	thrust_impulse_class(c->total_impulse_ns, c->impulse_class, sizeof c->impulse_class,
			     NULL, NULL);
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
