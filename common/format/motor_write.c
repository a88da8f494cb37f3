/*
 * motor_write.c - the .eng and .rse writers. They obey every rule of
 * docs/export.md for writing (7 fields, no t = 0 point, strictly
 * increasing times, fixed notation, no zero before the last point, last
 * point zero, no placeholder fields), refuse what the readers would
 * refuse or read back differently, and write through common/outfile.h
 * (temporary file, fsync, rename; no clobbering, no symlink followed,
 * never the input).
 */
#include "common/format/motor.h"
#include "common/format/motor_int.h"

#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "common/outfile.h"
#include "common/units.h"
#include "common/util.h"

/* Decimals of the points: at most 1 ns and 1 nN; fewer when they say the same. */
#define MOTOR_POINT_DECIMALS 9
#define MOTOR_SIZE_DECIMALS 3	/* header mm */
#define MOTOR_MASS_DECIMALS 7	/* header kg: 0.1 mg */
#define MOTOR_GRAM_DECIMALS 4	/* .rse g */

/* ---- numbers ----------------------------------------------------------- */

/*
 * Fixed notation, never exponent: the fewest decimals (up to max_dec)
 * that read back as exactly v, else v rounded to max_dec decimals.
 */
static void fmt_exact(char *buf, size_t size, double v, int max_dec)
{
	int d;

	for (d = 0; d <= max_dec; d++) {
		snprintf(buf, size, "%.*f", d, v);
		if (strtod(buf, NULL) == v)
			break;
	}
	if (d > max_dec) {
		/* rounded: without the trailing zeros of the rounding */
		char *dot = strchr(buf, '.'), *end = buf + strlen(buf) - 1;
		while (dot && end > dot && *end == '0')
			*end-- = '\0';
		if (dot && end == dot)
			*end = '\0';
	}
	if (strcmp(buf, "-0") == 0)
		snprintf(buf, size, "0");
}

/* ---- checks --------------------------------------------------------------- */

/*
 * A name the reader reads back as written: not empty, no blank (fields
 * are split at blanks), no ';' (a comment starts there), no control
 * character, and within the reader's buffer.
 */
static int name_problem(const char *s, size_t size, char *why, size_t wsize)
{
	if (!s[0]) {
		snprintf(why, wsize, "missing");
		return 1;
	}
	if (strlen(s) >= size) {
		snprintf(why, wsize, "longer than %zu characters in", size - 1);
		return 1;
	}
	for (const unsigned char *c = (const unsigned char *)s; *c; c++) {
		if (isspace(*c) || *c == ';' || *c < 0x20 || *c == 0x7f) {
			snprintf(why, wsize, "%s is not allowed in",
				 isspace(*c) ? "a blank" : *c == ';' ? "';'" : "a control character");
			return 1;
		}
	}
	return 0;
}

static int check_number(const char *path, double v, double max, const char *what,
			const char *opt, struct ad_error *err)
{
	if (!(v > 0))
		return ad_error_set(err, AD_ERR_ARG, "%s: missing the %s: give %s", path, what, opt);
	if (!(v <= max))
		return ad_error_set(err, AD_ERR_ARG, "%s: %s %g is beyond %g: give %s", path, what, v,
				    max, opt);
	return 0;
}

/*
 * The header checks both writers share: each missing field names the
 * `aerodaq thrust` option that supplies it.
 */
static int check_header(const char *path, const struct motor_curve *m, struct ad_error *err)
{
	char why[64];
	int rc;

	if (name_problem(m->name, sizeof(m->name), why, sizeof(why)))
		return ad_error_set(err, AD_ERR_ARG,
				    "%s: %s the motor name: give --name (one word, e.g. 'I65W')", path,
				    why);
	if ((rc = check_number(path, m->diameter_mm, MOTOR_MAX_DIAMETER_MM, "motor diameter",
			       "--diameter-mm", err)) ||
	    (rc = check_number(path, m->length_mm, MOTOR_MAX_LENGTH_MM, "motor length",
			       "--length-mm", err)))
		return rc;
	if (!m->delays[0])
		return ad_error_set(err, AD_ERR_ARG,
				    "%s: missing the delays: give --delays (e.g. 5-10-15, 0, P for "
				    "plugged, or 6-10-14-P)", path);
	if (!motor_delays_valid(m->delays, 1))
		return ad_error_set(err, AD_ERR_ARG,
				    "%s: --delays: expected whole seconds below %d or P separated by "
				    "'-' (6-10-14-P), got '%s'", path, ENG_DELAY_MAX, m->delays);
	if ((rc = check_number(path, m->prop_mass_kg, MOTOR_MAX_MASS_KG, "propellant mass",
			       "--prop-mass-kg", err)) ||
	    (rc = check_number(path, m->total_mass_kg, MOTOR_MAX_MASS_KG, "loaded motor mass",
			       "--motor-mass-kg", err)))
		return rc;
	if (m->prop_mass_kg > m->total_mass_kg)
		return ad_error_set(err, AD_ERR_ARG, "%s: --prop-mass-kg %g kg exceeds --motor-mass-kg %g kg",
				    path, m->prop_mass_kg, m->total_mass_kg);
	if (name_problem(m->manufacturer, sizeof(m->manufacturer), why, sizeof(why)))
		return ad_error_set(err, AD_ERR_ARG,
				    "%s: %s the manufacturer: give --manufacturer (one word, e.g. 'AT' or a "
				    "club name)", path, why);
	if (m->type[0] && !motor_type_name(m->type))
		return ad_error_set(err, AD_ERR_ARG,
				    "%s: motor type '%s': expected single-use, reloadable or hybrid",
				    path, m->type);
	return 0;
}

/*
 * Checks the points: first is the index of the first point to write (a
 * leading t = 0 point is the implied origin). The printed times must
 * still strictly increase.
 */
static int check_points(const char *path, const struct motor_curve *m, size_t *first,
			struct ad_error *err)
{
	size_t i0 = 0;
	double prev = 0;

	if (m->n > 0 && m->t_s[0] == 0) {
		if (m->f_n[0] != 0)
			return ad_error_set(err, AD_ERR_RANGE,
					    "%s: the curve has a thrust of %g N at t = 0; the (0,0) "
					    "point is implied", path, m->f_n[0]);
		i0 = 1;
	}
	if (m->n < i0 + 2)
		return ad_error_set(err, AD_ERR_RANGE,
				    "%s: a thrust curve needs at least 2 points after t = 0", path);
	for (size_t i = i0; i < m->n; i++) {
		char tb[64];
		double tw;
		if (!motor_in_range(m->t_s[i], MOTOR_MAX_TIME_S) ||
		    !motor_in_range(m->f_n[i], MOTOR_MAX_THRUST_N) || m->t_s[i] <= 0 ||
		    (i > i0 && m->t_s[i] <= m->t_s[i - 1]))
			return ad_error_set(err, AD_ERR_RANGE,
					    "%s: point %zu (%g s, %g N): expected increasing times "
					    "0 .. %g s and thrust 0 .. %g N", path, i + 1, m->t_s[i],
					    m->f_n[i], MOTOR_MAX_TIME_S, MOTOR_MAX_THRUST_N);
		if (i + 1 < m->n && !(m->f_n[i] > 0))
			return ad_error_set(err, AD_ERR_RANGE,
					    "%s: point %zu at %g s has zero thrust before the end of "
					    "the curve", path, i + 1, m->t_s[i]);
		fmt_exact(tb, sizeof(tb), m->t_s[i], MOTOR_POINT_DECIMALS);
		tw = strtod(tb, NULL);
		if (!(tw > prev))
			return ad_error_set(err, AD_ERR_RANGE,
					    "%s: points closer than 1 ns cannot be written", path);
		prev = tw;
	}
	if (m->f_n[m->n - 1] != 0)
		return ad_error_set(err, AD_ERR_RANGE,
				    "%s: the last point (%g s) must have zero thrust, got %g N", path,
				    m->t_s[m->n - 1], m->f_n[m->n - 1]);
	*first = i0;
	return 0;
}

/*
 * A thrust as printed: exact where it can be; an interior point that
 * would print as 0 is written as the smallest printable thrust, so that
 * no zero appears before the end.
 */
static void fmt_thrust(char *buf, size_t size, double f, int last)
{
	fmt_exact(buf, size, f, MOTOR_POINT_DECIMALS);
	if (!last && !(strtod(buf, NULL) > 0))
		snprintf(buf, size, "%.*f", MOTOR_POINT_DECIMALS, pow(10, -MOTOR_POINT_DECIMALS));
}

/* ---- .eng ---------------------------------------------------------------- */

static void eng_body(FILE *f, const struct motor_curve *m, size_t i0)
{
	char d[64], l[64], pm[64], tm[64];

	/* comment lines: every line of m->comment, prefixed "; " */
	for (const char *c = m->comment; *c;) {
		const char *nl = strchr(c, '\n');
		int len = nl ? (int)(nl - c) : (int)strlen(c);
		fprintf(f, "; %.*s\n", len, c);
		c += len + (nl ? 1 : 0);
	}
	fmt_exact(d, sizeof(d), m->diameter_mm, MOTOR_SIZE_DECIMALS);
	fmt_exact(l, sizeof(l), m->length_mm, MOTOR_SIZE_DECIMALS);
	fmt_exact(pm, sizeof(pm), m->prop_mass_kg, MOTOR_MASS_DECIMALS);
	fmt_exact(tm, sizeof(tm), m->total_mass_kg, MOTOR_MASS_DECIMALS);
	fprintf(f, "%s %s %s %s %s %s %s\n", m->name, d, l, m->delays, pm, tm, m->manufacturer);
	for (size_t i = i0; i < m->n; i++) {
		char t[64], th[64];
		fmt_exact(t, sizeof(t), m->t_s[i], MOTOR_POINT_DECIMALS);
		fmt_thrust(th, sizeof(th), m->f_n[i], i + 1 == m->n);
		fprintf(f, "%s %s\n", t, th);
	}
	fputs(";\n", f);
}

int motor_write_eng_opts(const char *path, const struct motor_curve *m,
			 const struct ad_out_opts *opts, struct ad_error *err)
{
	struct ad_out o;
	size_t i0;
	int rc;

	if ((rc = check_header(path, m, err)) || (rc = check_points(path, m, &i0, err)) ||
	    (rc = ad_out_open(&o, path, opts, err)))
		return rc;
	eng_body(o.fp, m, i0);
	return ad_out_commit(&o, err);
}

int motor_write_eng(const char *path, const struct motor_curve *m, struct ad_error *err)
{
	return motor_write_eng_opts(path, m, NULL, err);
}

/* ---- .rse ------------------------------------------------------------------ */

/* Writes s with &, <, >, " and ' escaped; control characters but \n, \t dropped. */
static void xml_escaped(FILE *f, const char *s)
{
	for (; *s; s++) {
		switch (*s) {
		case '&': fputs("&amp;", f); break;
		case '<': fputs("&lt;", f); break;
		case '>': fputs("&gt;", f); break;
		case '"': fputs("&quot;", f); break;
		case '\'': fputs("&apos;", f); break;
		default:
			if ((unsigned char)*s >= 0x20 || *s == '\n' || *s == '\t')
				fputc(*s, f);
		}
	}
}

static void xml_attr(FILE *f, const char *name, const char *value)
{
	fprintf(f, " %s=\"", name);
	xml_escaped(f, value);
	fputc('"', f);
}

/* The <engine ...> start tag: header values and the statistics of st. */
static void rse_engine_tag(FILE *f, const struct motor_curve *m, const struct motor_stats *st)
{
	char a[64], b[64], c[64], delays[96];
	double isp = st->total_impulse_ns / (m->prop_mass_kg * AD_G0);

	fputs("  <engine", f);
	xml_attr(f, "mfg", m->manufacturer);
	xml_attr(f, "code", m->name);
	if (m->type[0])
		xml_attr(f, "Type", motor_type_name(m->type));
	fmt_exact(a, sizeof(a), m->diameter_mm, MOTOR_SIZE_DECIMALS);
	fmt_exact(b, sizeof(b), m->length_mm, MOTOR_SIZE_DECIMALS);
	fprintf(f, " dia=\"%s\" len=\"%s\"", a, b);
	fmt_exact(a, sizeof(a), m->total_mass_kg * 1000, MOTOR_GRAM_DECIMALS);
	fmt_exact(b, sizeof(b), m->prop_mass_kg * 1000, MOTOR_GRAM_DECIMALS);
	motor_delays_to_rse(m->delays, delays, sizeof(delays));
	fprintf(f, " initWt=\"%s\" propWt=\"%s\" delays=\"%s\"", a, b, delays);
	fputs(" auto-calc-mass=\"1\" auto-calc-cg=\"1\"", f);
	fmt_exact(a, sizeof(a), st->average_thrust_n, 3);
	fmt_exact(b, sizeof(b), st->peak_thrust_n, 3);
	fprintf(f, " avgThrust=\"%s\" peakThrust=\"%s\" throatDia=\"0.\" exitDia=\"0.\"", a, b);
	fmt_exact(a, sizeof(a), st->total_impulse_ns, 3);
	fmt_exact(b, sizeof(b), st->burn_time_s, 4);
	fmt_exact(c, sizeof(c), 100.0 * m->prop_mass_kg / m->total_mass_kg, 3);
	fprintf(f, " Itot=\"%s\" burn-time=\"%s\" massFrac=\"%s\"", a, b, c);
	fmt_exact(a, sizeof(a), isp, 2);
	fprintf(f, " Isp=\"%s\" tDiv=\"10\" tStep=\"-1.\" tFix=\"1\" FDiv=\"10\" "
		   "FStep=\"-1.\" FFix=\"1\" mDiv=\"10\" mStep=\"-1.\" mFix=\"1\" "
		   "cgDiv=\"10\" cgStep=\"-1.\" cgFix=\"1\">\n", a);
}

/*
 * The points with the explicit (0,0) start. m is the propellant left at
 * t, falling from propWt to 0 in proportion to the impulse delivered so
 * far (the usual assumption of a constant effective exhaust velocity);
 * cg, unknown from a static test, at half the motor's length
 * (OpenRocket's assumption for .eng). OpenRocket recomputes both with
 * auto-calc-mass="1".
 */
static void rse_points(FILE *f, const struct motor_curve *m, size_t i0, double total_ns)
{
	char t[64], th[64], rem_s[64], cg[64];
	double cum = 0, tp = 0, fp = 0;

	fmt_exact(rem_s, sizeof(rem_s), m->prop_mass_kg * 1000, MOTOR_GRAM_DECIMALS);
	fmt_exact(cg, sizeof(cg), m->length_mm / 2, MOTOR_SIZE_DECIMALS);
	fprintf(f, "    <eng-data t=\"0\" f=\"0\" m=\"%s\" cg=\"%s\"/>\n", rem_s, cg);
	for (size_t i = i0; i < m->n; i++) {
		double rem;
		cum += 0.5 * (m->f_n[i] + fp) * (m->t_s[i] - tp);
		tp = m->t_s[i];
		fp = m->f_n[i];
		rem = m->prop_mass_kg * 1000 * (1.0 - (total_ns > 0 ? cum / total_ns : 1.0));
		if (i + 1 == m->n || rem < 0)
			rem = 0;
		fmt_exact(t, sizeof(t), m->t_s[i], MOTOR_POINT_DECIMALS);
		fmt_thrust(th, sizeof(th), m->f_n[i], i + 1 == m->n);
		fmt_exact(rem_s, sizeof(rem_s), rem, 3);
		fprintf(f, "    <eng-data t=\"%s\" f=\"%s\" m=\"%s\" cg=\"%s\"/>\n", t, th, rem_s, cg);
	}
}

/*
 * RockSim .rse. Header statistics come from st (analysis/curve.h computes
 * them with the definitions of thrust.h: 5 % burn window, average =
 * window impulse / burn time).
 */
int motor_write_rse_opts(const char *path, const struct motor_curve *m,
			 const struct motor_stats *st, const struct ad_out_opts *opts,
			 struct ad_error *err)
{
	struct ad_out o;
	size_t i0;
	int rc;

	if ((rc = check_header(path, m, err)) || (rc = check_points(path, m, &i0, err)))
		return rc;
	if (!(st->peak_thrust_n > 0) || !(st->burn_time_s > 0))
		return ad_error_set(err, AD_ERR_RANGE, "%s: the curve has no thrust", path);
	if ((rc = ad_out_open(&o, path, opts, err)))
		return rc;
	fputs("<engine-database>\n <engine-list>\n", o.fp);
	rse_engine_tag(o.fp, m, st);
	fputs("   <comments>", o.fp);
	xml_escaped(o.fp, m->comment);
	fputs("</comments>\n   <data>\n", o.fp);
	rse_points(o.fp, m, i0, st->total_impulse_ns);
	fputs("   </data>\n  </engine>\n </engine-list>\n</engine-database>\n", o.fp);
	return ad_out_commit(&o, err);
}

int motor_write_rse(const char *path, const struct motor_curve *m,
		    const struct motor_stats *st, struct ad_error *err)
{
	return motor_write_rse_opts(path, m, st, NULL, err);
}
