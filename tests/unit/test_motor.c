/* Unit tests of analysis/motor.c: .eng and .rse readers (real ThrustCurve
 * files, tolerant variants, corrupt fixtures), writers checked against
 * every rule of reference/static-test.md by an independent checker, and
 * the curve reduction (impulse within 0.5 %, peak kept). */
#include "tests/test.h"

#include <ctype.h>
#include <stdlib.h>

#include "analysis/curve.h"
#include "common/format/motor.h"
#include "analysis/thrust.h"
#include "common/err.h"
#include "common/log.h"
#include "common/util.h"



/* Certified total impulse from the fixture's comment ("total impulse 56.9 N s"). */
static double certified_impulse(const char *comment)
{
	const char *p = strstr(comment, "total impulse ");
	return p ? strtod(p + strlen("total impulse "), NULL) : NAN;
}

static const char *const real_motors[] = {
	"AeroTech_F32T.eng", "AeroTech_G80T.eng", "AeroTech_I65W.eng",
	"AeroTech_J125W.eng", "AeroTech_K550W.eng", "AeroTech_M1297W.eng",
};

/* The real files read, header as written; the curve's own impulse agrees
 * with the certified total impulse in the comment within the certification
 * tolerance (NFPA 1125: 6.7 %, reference/static-test.md). Measured: F32T
 * -0.31 %, G80T -0.71 %, I65W +4.67 %, J125W +0.20 %, K550W +5.58 %,
 * M1297W -0.06 % (the I65W and K550W data files are other firings than
 * the certification's); the four close ones are held to 1 %. */
TEST(real_fixtures_read)
{
	for (size_t i = 0; i < AD_ARRAY_SIZE(real_motors); i++) {
		char rel[128];
		struct motor_curve m;
		struct ad_error err = TEST_ERROR;
		size_t count = 0;
		snprintf(rel, sizeof(rel), "motors/%s", real_motors[i]);
		CHECK_INT(motor_read_eng(test_fixture(rel), 0, &m, &count, &err), 0);
		CHECK_INT(count, 1);
		CHECK(m.n >= 20);
		CHECK_STR(m.manufacturer, "AT");
		double cert = certified_impulse(m.comment);
		CHECK_MSG(isfinite(cert), "%s: no certified impulse in '%s'", rel, m.comment);
		CHECK_REL(motor_total_impulse(&m), cert, 0.067);
		if (!strstr(rel, "I65W") && !strstr(rel, "K550W"))
			CHECK_REL(motor_total_impulse(&m), cert, 0.01);
		CHECK_NEAR(m.f_n[m.n - 1], 0.0, 0);
		motor_curve_free(&m);
	}
}

TEST(f32_header_fields)
{
	struct motor_curve m;
	CHECK_INT(motor_read(test_fixture("motors/AeroTech_F32T.eng"), 0, &m, NULL, NULL), 0);
	CHECK_STR(m.name, "F32T");
	CHECK_NEAR(m.diameter_mm, 24, 0);
	CHECK_NEAR(m.length_mm, 95, 0);
	CHECK_STR(m.delays, "4-6-8");
	CHECK_NEAR(m.prop_mass_kg, 0.031, 1e-12);
	CHECK_NEAR(m.total_mass_kg, 0.064, 1e-12);
	CHECK_INT(m.n, 31);
	CHECK_NEAR(m.t_s[0], 0.17, 1e-12);
	CHECK_NEAR(m.f_n[0], 0.237, 1e-12);
	CHECK(strstr(m.comment, "certified by National Association of Rocketry") != NULL);
	/* linear interpolation between points 0.2360 56.960 and 0.2580 58.400 */
	CHECK_NEAR(motor_thrust_at(&m, 0.247), 56.96 + (58.4 - 56.96) * 0.5, 1e-9);
	CHECK_NEAR(motor_thrust_at(&m, 0.085), 0.237 / 2, 1e-12);	/* from (0,0) */
	CHECK_NEAR(motor_thrust_at(&m, 3.0), 0, 0);
	motor_curve_free(&m);
}

/* What real files contain and OpenRocket accepts: several motors,
 * tabs, CRLF, ';' after data, exponent notation, ISO-8859-1, a t = 0
 * first point (warned). */
TEST(tolerant_reader)
{
	const char *p = test_tmp_path("tolerant.eng");
	struct motor_curve m;
	size_t count = 0;
	unsigned w0;
	struct ad_error err = TEST_ERROR;
	test_write_file(p,
		   "; first motor, Latin-1 comment: 20 \xb0" "C, \xe9t\xe9\r\n"
		   "A8\t18 70 3-5 .0033 .0162 E\r\n"
		   "0 0\r\n"
		   "0.1\t5.0 ; peak\r\n"
		   "2.5e-1 3\r\n"
		   "0.7 0\r\n"
		   ";\r\n"
		   "; second motor\n"
		   "B6 18 70 0-4 0.0062 0.0192 E\n"
		   "0.1 12\n"
		   "0.8 0\n");
	w0 = test_log()->warnings;
	CHECK_INT(motor_read_eng(p, 0, &m, &count, &err), 0);
	CHECK_MSG(test_log()->warnings > w0, "no warning for the t = 0 point");
	CHECK_INT(count, 2);
	CHECK_STR(m.name, "A8");
	CHECK_NEAR(m.prop_mass_kg, 0.0033, 1e-15);
	CHECK_INT(m.n, 4);
	CHECK_NEAR(m.t_s[2], 0.25, 1e-15);
	CHECK(strstr(m.comment, "20 \xc2\xb0" "C, \xc3\xa9t\xc3\xa9") != NULL);	/* as UTF-8 */
	/* impulse: (0,0)-(0.1,5) 0.25 + (0.1,5)-(0.25,3) 0.6 + (0.25,3)-(0.7,0) 0.675 */
	CHECK_NEAR(motor_total_impulse(&m), 0.25 + 0.6 + 0.675, 1e-12);
	motor_curve_free(&m);
	CHECK_INT(motor_read_eng(p, 1, &m, &count, &err), 0);
	CHECK_STR(m.name, "B6");
	CHECK_STR(m.delays, "0-4");
	CHECK(strstr(m.comment, "second motor") != NULL);
	CHECK_INT(m.n, 2);
	motor_curve_free(&m);
	CHECK_INT(motor_read_eng(p, 2, &m, &count, &err), AD_ERR_NOTFOUND);
	CHECK_INT(motor_read(test_tmp_path("x.txt"), 0, &m, NULL, &err), AD_ERR_ARG);
	CHECK_INT(motor_read_eng(test_tmp_path("does-not-exist.eng"), 0, &m, NULL, &err),
		  AD_ERR_NOTFOUND);
}

/* Every corrupt fixture: AD_ERR_FORMAT and "PATH:LINE:" naming the line. */
TEST(corrupt_eng_fixtures)
{
	static const struct {
		const char *file;
		int line;
		const char *what;
	} cases[] = {
		{ "header_6_fields.eng", 2, "7 fields" },
		{ "header_8_fields.eng", 2, "7 fields" },
		{ "nonincreasing_time.eng", 5, "strictly increase" },
		{ "duplicate_time.eng", 5, "strictly increase" },
		{ "non_numeric_thrust.eng", 4, "two numbers" },
		{ "negative_thrust.eng", 5, "thrust >= 0" },
		{ "prop_gt_total.eng", 2, "propellant mass <= total mass" },
		{ "no_data.eng", 2, "thrust points" },
		{ "three_numbers.eng", 4, "two numbers" },
		{ "text_after_data.eng", 6, "7 fields" },
		{ "comments_only.eng", 2, "expected a motor" },
		{ "header_bad_diameter.eng", 2, "diameter" },
		{ "data_before_header.eng", 2, "header line before" },
		{ "binary_nul.eng", 3, "NUL byte" },
		{ "second_motor_bad.eng", 8, "two numbers" },
	};
	for (size_t i = 0; i < AD_ARRAY_SIZE(cases); i++) {
		char rel[128], want[600];
		struct motor_curve m;
		struct ad_error err = TEST_ERROR;
		snprintf(rel, sizeof(rel), "corrupt/eng/%s", cases[i].file);
		const char *path = test_fixture(rel);
		snprintf(want, sizeof(want), "%s:%d: ", path, cases[i].line);
		CHECK_INT(motor_read_eng(path, 0, &m, NULL, &err), AD_ERR_FORMAT);
		CHECK_MSG(strstr(err.msg, want) == err.msg, "%s: message '%s' lacks '%s'",
			  cases[i].file, err.msg, want);
		CHECK_MSG(strstr(err.msg, cases[i].what) != NULL, "%s: message '%s' lacks '%s'",
			  cases[i].file, err.msg, cases[i].what);
		CHECK(m.t_s == NULL && m.n == 0);
	}
}

TEST(corrupt_rse_fixtures)
{
	static const struct {
		const char *file;
		int line;
		const char *what;
	} cases[] = {
		/* expat's findings: "malformed XML: <expat's words>" at expat's line */
		{ "unclosed_engine.rse", 9, "mismatched tag (expected </engine>)" },
		{ "unquoted_attr.rse", 3, "malformed XML: not well-formed" },
		{ "missing_code.rse", 3, "code=" },
		{ "non_numeric_f.rse", 6, "attribute f" },
		{ "nonincreasing_t.rse", 7, "strictly increase" },
		{ "bare_ampersand.rse", 3, "malformed XML: not well-formed" },
		{ "mismatched_tag.rse", 8, "mismatched tag (expected </data>)" },
		{ "no_engine.rse", 5, "<engine>" },
		{ "unterminated_comment.rse", 3, "malformed XML: unclosed token" },
		{ "no_points.rse", 6, "eng-data" },
		{ "prop_gt_init.rse", 3, "propWt <= initWt" },
		{ "negative_f.rse", 7, "number >= 0" },
		{ "truncated_tag.rse", 6, "malformed XML: unclosed token" },
	};
	for (size_t i = 0; i < AD_ARRAY_SIZE(cases); i++) {
		char rel[128], want[600];
		struct motor_curve m;
		struct ad_error err = TEST_ERROR;
		snprintf(rel, sizeof(rel), "corrupt/rse/%s", cases[i].file);
		const char *path = test_fixture(rel);
		snprintf(want, sizeof(want), "%s:%d: ", path, cases[i].line);
		CHECK_INT(motor_read(path, 0, &m, NULL, &err), AD_ERR_FORMAT);
		CHECK_MSG(strstr(err.msg, want) == err.msg, "%s: message '%s' lacks '%s'",
			  cases[i].file, err.msg, want);
		CHECK_MSG(strstr(err.msg, cases[i].what) != NULL, "%s: message '%s' lacks '%s'",
			  cases[i].file, err.msg, cases[i].what);
	}
}

/* The good .rse fixture: grams -> kg, t = 0 point dropped, entities,
 * delays "4,6,8" -> "4-6-8" and "1000" -> "P"; same curve as the .eng. */
TEST(rse_reader_good)
{
	struct motor_curve r, e;
	size_t count = 0;
	struct ad_error err = TEST_ERROR;
	CHECK_INT(motor_read(test_fixture("rse/test_two_engines.rse"), 0, &r, &count, &err), 0);
	CHECK_INT(count, 2);
	CHECK_STR(r.name, "F32T");
	CHECK_STR(r.manufacturer, "AeroTech");
	CHECK_STR(r.type, "single-use");
	CHECK_STR(r.delays, "4-6-8");
	CHECK_NEAR(r.diameter_mm, 24, 0);
	CHECK_NEAR(r.prop_mass_kg, 0.031, 1e-12);
	CHECK_NEAR(r.total_mass_kg, 0.064, 1e-12);
	CHECK(strstr(r.comment, "Blue Thunder & friends: <certified>") != NULL);
	CHECK_INT(motor_read(test_fixture("motors/AeroTech_F32T.eng"), 0, &e, NULL, NULL), 0);
	CHECK_INT(r.n, e.n);
	CHECK_NEAR(motor_total_impulse(&r), motor_total_impulse(&e), 1e-9);
	CHECK(r.m_g && r.m_g[r.n - 1] == 0 && r.m_g[0] < 31.0);
	motor_curve_free(&r);
	motor_curve_free(&e);
	CHECK_INT(motor_read(test_fixture("rse/test_two_engines.rse"), 1, &r, NULL, &err), 0);
	CHECK_STR(r.name, "H100");
	CHECK_STR(r.delays, "P");
	CHECK_INT(r.n, 5);
	motor_curve_free(&r);
}

/* ---- an independent checker of written .eng files ---------------------- */

/*
 * Checks the text of an .eng file against reference/static-test.md:
 * ';' comment lines first, a 7-field header, then "time thrust" lines of
 * exactly two plain decimal numbers (no exponent), times strictly
 * increasing from > 0 (no t = 0 point), no zero thrust before the last
 * point, the last point zero, at most max_points points, nothing but ';'
 * lines after the data, no tabs. Returns NULL or what is wrong.
 */
static const char *eng_rule_violation(const char *path, size_t max_points, size_t *n_points)
{
	static char why[256];
	char line[512];
	FILE *f = fopen(path, "r");
	int state = 0;	/* 0 comments, 1 data, 2 trailer */
	size_t n = 0;
	double tprev = 0, flast = -1;

	if (!f)
		return "cannot open";
	while (fgets(line, sizeof(line), f)) {
		char *s = line, *fields[9];
		size_t nf = 0;
		line[strcspn(line, "\n")] = '\0';
		if (strchr(line, '\t')) {
			snprintf(why, sizeof(why), "tab in '%.100s'", line);
			goto bad;
		}
		if (line[0] == ';') {
			if (state == 1)
				state = 2;
			continue;
		}
		if (state == 2) {
			snprintf(why, sizeof(why), "text after the data: '%.100s'", line);
			goto bad;
		}
		for (char *tok = strtok(s, " "); tok && nf < 9; tok = strtok(NULL, " "))
			fields[nf++] = tok;
		if (state == 0) {
			if (nf != 7) {
				snprintf(why, sizeof(why), "header has %zu fields", nf);
				goto bad;
			}
			for (int k = 1; k <= 5; k++) {
				if (k == 3)
					continue;
				if (strpbrk(fields[k], "eE") || !isdigit((unsigned char)fields[k][0])) {
					snprintf(why, sizeof(why), "header field %d '%s'", k + 1, fields[k]);
					goto bad;
				}
			}
			state = 1;
			continue;
		}
		if (nf != 2) {
			snprintf(why, sizeof(why), "data line with %zu fields", nf);
			goto bad;
		}
		for (int k = 0; k < 2; k++)
			for (const char *c = fields[k]; *c; c++)
				if (!isdigit((unsigned char)*c) && *c != '.') {
					snprintf(why, sizeof(why), "not a plain decimal: '%s'", fields[k]);
					goto bad;
				}
		double t = strtod(fields[0], NULL), th = strtod(fields[1], NULL);
		if (t <= tprev) {
			snprintf(why, sizeof(why), "time %s not above %g (or t = 0 point)", fields[0], tprev);
			goto bad;
		}
		if (flast == 0) {
			snprintf(why, sizeof(why), "zero thrust before the end at %g", tprev);
			goto bad;
		}
		tprev = t;
		flast = th;
		n++;
	}
	fclose(f);
	if (n_points)
		*n_points = n;
	if (n == 0)
		return "no data";
	if (flast != 0)
		return "last point not zero thrust";
	if (n > max_points) {
		snprintf(why, sizeof(why), "%zu points, more than %zu", n, max_points);
		return why;
	}
	return NULL;
bad:
	fclose(f);
	return why;
}

static void fill_header(struct motor_curve *m)
{
	ad_strlcpy(m->name, "K550W", sizeof(m->name));
	ad_strlcpy(m->manufacturer, "AT", sizeof(m->manufacturer));
	ad_strlcpy(m->delays, "6-8-10", sizeof(m->delays));
	m->diameter_mm = 54;
	m->length_mm = 410;
	m->prop_mass_kg = 0.8891;
	m->total_mass_kg = 1.487;
}

/* Dense 1 kHz resampling of a real curve (what a stand records). */
static size_t dense_curve(const struct motor_curve *m, double rate, double **t, double **f)
{
	double end = m->t_s[m->n - 1];
	size_t n = (size_t)(end * rate) + 1;
	*t = malloc(n * sizeof(double));
	*f = malloc(n * sizeof(double));
	for (size_t i = 0; i < n; i++) {
		(*t)[i] = (double)i / rate;
		(*f)[i] = motor_thrust_at(m, (*t)[i]);
	}
	(*f)[n - 1] = 0;
	return n;
}

/* Every real curve: dense 1 kHz -> 32 points -> .eng -> rules checked ->
 * re-read -> impulse within 0.5 % of the dense one, peak kept. */
TEST(reduce_write_reread_real_curves)
{
	for (size_t i = 0; i < AD_ARRAY_SIZE(real_motors); i++) {
		char rel[128];
		struct motor_curve m, red, back;
		struct ad_error err = TEST_ERROR;
		double *t, *f, dense_imp, dense_peak = 0;
		size_t n, np = 0;
		const char *why, *out;
		char name[64];
		snprintf(rel, sizeof(rel), "motors/%s", real_motors[i]);
		snprintf(name, sizeof(name), "reduced-%zu.eng", i);
		out = test_tmp_path(name);	/* the writer replaces no file */
		CHECK_INT(motor_read_eng(test_fixture(rel), 0, &m, NULL, NULL), 0);
		n = dense_curve(&m, 1000, &t, &f);
		for (size_t k = 0; k < n; k++)
			if (f[k] > dense_peak)
				dense_peak = f[k];
		dense_imp = thrust_integrate(t, f, n, 0, t[n - 1]);
		CHECK_INT(curve_reduce(t, f, n, 32, 0.005, &red, &err), 0);
		CHECK(red.n <= 32);
		fill_header(&red);
		snprintf(red.comment, sizeof(red.comment), "reduced from %s\nline two", rel);
		CHECK_INT(motor_write_eng(out, &red, &err), 0);
		why = eng_rule_violation(out, 32, &np);
		CHECK_MSG(why == NULL, "%s: %s", rel, why);
		CHECK_INT(motor_read_eng(out, 0, &back, NULL, &err), 0);
		CHECK_REL(motor_total_impulse(&back), dense_imp, 0.005);
		double pk = 0;
		for (size_t k = 0; k < back.n; k++)
			if (back.f_n[k] > pk)
				pk = back.f_n[k];
		CHECK_NEAR(pk, dense_peak, 0.0005 + 1e-9);
		CHECK(strstr(back.comment, "line two") != NULL);
		CHECK_STR(back.name, "K550W");
		motor_curve_free(&m);
		motor_curve_free(&red);
		motor_curve_free(&back);
		free(t);
		free(f);
	}
}

/* --points N is obeyed for small N, and a reduction that cannot reach
 * 0.5 % says so instead of writing a wrong curve. */
TEST(reduce_point_limit)
{
	struct motor_curve m, red;
	struct ad_error err = TEST_ERROR;
	double *t, *f;
	size_t n;
	CHECK_INT(motor_read_eng(test_fixture("motors/AeroTech_J125W.eng"), 0, &m, NULL, NULL), 0);
	n = dense_curve(&m, 1000, &t, &f);
	CHECK_INT(curve_reduce(t, f, n, 12, 0.005, &red, &err), 0);
	CHECK(red.n <= 12);
	motor_curve_free(&red);
	CHECK_INT(curve_reduce(t, f, n, 3, 0.0001, &red, &err), AD_ERR_NUMERIC);
	CHECK(strstr(err.msg, "--points") != NULL);
	CHECK_INT(curve_reduce(t, f, n, 2, 0.005, &red, &err), AD_ERR_ARG);
	motor_curve_free(&m);
	free(t);
	free(f);
}

/* A record that ends while still thrusting gets a closing zero; a record
 * starting at t = 0 with thrust starts at (0,0). */
TEST(reduce_closes_curve)
{
	double t[] = { 0, 1, 2, 3 }, f[] = { 0, 10, 10, 5 };
	struct motor_curve red;
	CHECK_INT(curve_reduce(t, f, 4, 32, 0.5, &red, NULL), 0);
	CHECK_NEAR(red.t_s[red.n - 1], 4, 1e-12);
	CHECK_NEAR(red.f_n[red.n - 1], 0, 0);
	CHECK(red.t_s[0] > 0);
	motor_curve_free(&red);
}

/* Missing header values: an error naming the option, never a placeholder. */
TEST(writer_refuses_missing_fields)
{
	static const struct {
		const char *opt;
	} opts[] = { { "--name" }, { "--diameter-mm" }, { "--length-mm" }, { "--delays" },
		     { "--prop-mass-kg" }, { "--motor-mass-kg" }, { "--manufacturer" } };
	double t[] = { 0.1, 0.5, 1.0 }, f[] = { 10, 20, 0 };
	for (size_t i = 0; i < AD_ARRAY_SIZE(opts); i++) {
		struct motor_curve m;
		struct ad_error err = TEST_ERROR;
		motor_curve_init(&m);
		fill_header(&m);
		m.n = 3;
		m.t_s = t;
		m.f_n = f;
		switch (i) {
		case 0: m.name[0] = '\0'; break;
		case 1: m.diameter_mm = 0; break;
		case 2: m.length_mm = 0; break;
		case 3: m.delays[0] = '\0'; break;
		case 4: m.prop_mass_kg = 0; break;
		case 5: m.total_mass_kg = 0; break;
		case 6: m.manufacturer[0] = '\0'; break;
		}
		CHECK_INT(motor_write_eng(test_tmp_path("missing.eng"), &m, &err), AD_ERR_ARG);
		CHECK_MSG(strstr(err.msg, opts[i].opt) != NULL, "'%s' lacks %s", err.msg, opts[i].opt);
		CHECK_INT(curve_write_rse(test_tmp_path("missing.rse"), &m, &err), AD_ERR_ARG);
		CHECK_MSG(strstr(err.msg, opts[i].opt) != NULL, "'%s' lacks %s", err.msg, opts[i].opt);
	}
	{
		struct motor_curve m;
		struct ad_error err = TEST_ERROR;
		motor_curve_init(&m);
		fill_header(&m);
		m.n = 3;
		m.t_s = t;
		m.f_n = f;
		ad_strlcpy(m.delays, "5,10", sizeof(m.delays));
		CHECK_INT(motor_write_eng(test_tmp_path("bad.eng"), &m, &err), AD_ERR_ARG);
		fill_header(&m);
		ad_strlcpy(m.name, "K 550", sizeof(m.name));
		CHECK_INT(motor_write_eng(test_tmp_path("bad.eng"), &m, &err), AD_ERR_ARG);
		fill_header(&m);
		m.prop_mass_kg = 2;
		CHECK_INT(motor_write_eng(test_tmp_path("bad.eng"), &m, &err), AD_ERR_ARG);
		fill_header(&m);
		f[2] = 1;	/* last point not zero */
		CHECK_INT(motor_write_eng(test_tmp_path("bad.eng"), &m, &err), AD_ERR_RANGE);
		f[2] = 0;
		f[1] = 0;	/* zero before the end */
		CHECK_INT(motor_write_eng(test_tmp_path("bad.eng"), &m, &err), AD_ERR_RANGE);
		f[1] = 20;
	}
}

/* Times 0.1 ms apart: the writer uses enough decimals to keep them apart
 * (fixed notation, never exponent). Large thrusts stay plain too. */
TEST(writer_fixed_notation)
{
	double t[] = { 0.0001, 0.0002, 0.0003, 12.5 }, f[] = { 15000.25, 123456.5, 0.00001, 0 };
	struct motor_curve m, back;
	const char *p = test_tmp_path("fine.eng"), *why;
	motor_curve_init(&m);
	fill_header(&m);
	m.n = 4;
	m.t_s = t;
	m.f_n = f;
	CHECK_INT(motor_write_eng(p, &m, NULL), 0);
	why = eng_rule_violation(p, 32, NULL);
	CHECK_MSG(why == NULL, "%s", why);
	CHECK_INT(motor_read_eng(p, 0, &back, NULL, NULL), 0);
	CHECK_INT(back.n, 4);
	CHECK_NEAR(back.t_s[1], 0.0002, 1e-15);
	CHECK_NEAR(back.f_n[1], 123456.5, 1e-9);
	CHECK(back.f_n[2] == 0.00001);	/* as it was: no rounding to zero before the end */
	CHECK(back.f_n[0] == 15000.25 && back.t_s[0] == 0.0001);
	motor_curve_free(&back);
}

/* ---- .rse: well-formed XML and the RockSim rules ------------------------- */

/*
 * A minimal well-formedness check written independently of the reader:
 * every '<' opens a tag that closes with '>', element names balance,
 * attribute values are quoted, '&' only starts one of the five entities.
 */
static const char *xml_violation(const char *text)
{
	static char why[200];
	const char *stack[32];
	size_t len[32], depth = 0;
	for (const char *p = text; *p; p++) {
		if (*p == '&') {
			if (strncmp(p, "&amp;", 5) && strncmp(p, "&lt;", 4) && strncmp(p, "&gt;", 4) &&
			    strncmp(p, "&quot;", 6) && strncmp(p, "&apos;", 6))
				return "bare &";
			continue;
		}
		if (*p != '<')
			continue;
		const char *end = strchr(p, '>');
		if (!end)
			return "unterminated tag";
		int closing = p[1] == '/', empty = end[-1] == '/';
		const char *name = p + 1 + closing;
		size_t nl = strcspn(name, " \t\n/>");
		for (const char *q = name + nl; q < end; q++)
			if (*q == '=' && q[1] != '"')
				return "unquoted attribute";
		if (closing) {
			if (!depth || len[depth - 1] != nl || strncmp(stack[depth - 1], name, nl)) {
				snprintf(why, sizeof(why), "unbalanced </%.*s>", (int)nl, name);
				return why;
			}
			depth--;
		} else if (!empty) {
			stack[depth] = name;
			len[depth++] = nl;
		}
		p = end;
	}
	return depth ? "unclosed element" : NULL;
}

static const char *attr(const char *text, const char *name, char *buf, size_t size)
{
	char key[64];
	snprintf(key, sizeof(key), " %s=\"", name);
	const char *p = strstr(text, key);
	if (!p)
		return NULL;
	p += strlen(key);
	size_t n = strcspn(p, "\"");
	snprintf(buf, size, "%.*s", (int)n, p);
	return buf;
}

TEST(rse_write_reread)
{
	struct motor_curve m, red, back;
	struct ad_error err = TEST_ERROR;
	double *t, *f;
	size_t n;
	const char *p = test_tmp_path("out.rse");
	char buf[256];
	CHECK_INT(motor_read_eng(test_fixture("motors/AeroTech_K550W.eng"), 0, &m, NULL, NULL), 0);
	n = dense_curve(&m, 1000, &t, &f);
	CHECK_INT(curve_reduce(t, f, n, 32, 0.005, &red, &err), 0);
	fill_header(&red);
	ad_strlcpy(red.manufacturer, "A&T<\"x\">", sizeof(red.manufacturer));
	ad_strlcpy(red.delays, "P", sizeof(red.delays));
	ad_strlcpy(red.comment, "measured 'here' & <now>", sizeof(red.comment));
	/* a manufacturer with XML specials is fine in .rse (no spaces) */
	CHECK_INT(curve_write_rse(p, &red, &err), 0);
	FILE *fp = fopen(p, "r");
	static char text[65536];
	size_t got = fread(text, 1, sizeof(text) - 1, fp);
	text[got] = '\0';
	fclose(fp);
	const char *why = xml_violation(text);
	CHECK_MSG(why == NULL, "%s", why);
	CHECK(strstr(text, "<eng-data t=\"0\" f=\"0\" m=\"889.1\"") != NULL);
	CHECK_STR(attr(text, "delays", buf, sizeof(buf)), "1000");
	CHECK_STR(attr(text, "dia", buf, sizeof(buf)), "54");
	CHECK_STR(attr(text, "initWt", buf, sizeof(buf)), "1487");
	CHECK_STR(attr(text, "propWt", buf, sizeof(buf)), "889.1");
	CHECK(strpbrk(text, "eE") == NULL || strstr(text, "e+") == NULL);
	CHECK_INT(motor_read_rse(p, 0, &back, NULL, &err), 0);
	CHECK_STR(back.manufacturer, "A&T<\"x\">");
	CHECK_STR(back.delays, "P");
	CHECK_STR(back.comment, "measured 'here' & <now>");
	CHECK_INT(back.n, red.n);
	CHECK_NEAR(back.prop_mass_kg, 0.8891, 1e-12);
	CHECK_REL(motor_total_impulse(&back), motor_total_impulse(&red), 1e-4);
	CHECK_REL(motor_total_impulse(&back), thrust_integrate(t, f, n, 0, t[n - 1]), 0.005);
	/* m: propellant left, falls from propWt to 0 in proportion to the
	 * impulse delivered (checked at every point against the curve) */
	{
		double cum = 0, tp = 0, fp2 = 0, tot = motor_total_impulse(&back);
		for (size_t i = 0; i < back.n; i++) {
			cum += 0.5 * (back.f_n[i] + fp2) * (back.t_s[i] - tp);
			tp = back.t_s[i];
			fp2 = back.f_n[i];
			CHECK_NEAR(back.m_g[i], 889.1 * (1 - cum / tot), 0.0006 + 889.1 * 2e-4);
			CHECK_NEAR(back.cg_mm[i], 205, 1e-9);
		}
		CHECK_NEAR(back.m_g[back.n - 1], 0, 0);
	}
	/* Itot and avgThrust attributes from the curve */
	CHECK_REL(strtod(attr(text, "Itot", buf, sizeof(buf)), NULL), motor_total_impulse(&red), 1e-4);
	motor_curve_free(&m);
	motor_curve_free(&red);
	motor_curve_free(&back);
	free(t);
	free(f);
}

/* ---- mutation fuzzing of both readers ------------------------------------ */

static unsigned long long fz = 0x9e3779b97f4a7c15ULL;
static unsigned fz_next(unsigned n)
{
	fz ^= fz << 13;
	fz ^= fz >> 7;
	fz ^= fz << 17;
	return (unsigned)(fz % n);
}

/* Random byte flips, insertions of format characters, deletions and
 * truncations of a good file: the reader either accepts it or fails with
 * a message naming the file (PATH:LINE or PATH:), never crashes (the
 * sanitizer build runs this too). */
static void fuzz_reader(const char *good, const char *name, int rse)
{
	static const char specials[] = "<>\"'&;=/ \t\n\r-.e0123456789\xff\x80";
	FILE *f = fopen(good, "rb");
	char src[16384], buf[20000];
	size_t n = fread(src, 1, sizeof(src), f);
	fclose(f);
	const char *p = test_tmp_path(name);
	size_t accepted = 0, rejected = 0;
	for (int it = 0; it < 1000; it++) {
		size_t m = n;
		memcpy(buf, src, n);
		for (unsigned k = 0, edits = 1 + fz_next(4); k < edits; k++) {
			unsigned op = fz_next(4), at = fz_next((unsigned)m);
			if (op == 0)
				buf[at] = (char)fz_next(256);
			else if (op == 1 && m + 1 < sizeof(buf)) {
				memmove(buf + at + 1, buf + at, m - at);
				buf[at] = specials[fz_next(sizeof(specials) - 1)];
				m++;
			} else if (op == 2 && m > 1) {
				memmove(buf + at, buf + at + 1, m - at - 1);
				m--;
			} else if (op == 3) {
				m = at + 1;
			}
		}
		FILE *o = fopen(p, "wb");
		fwrite(buf, 1, m, o);
		fclose(o);
		struct motor_curve mc;
		struct ad_error err = TEST_ERROR;
		int rc = rse ? motor_read_rse(p, 0, &mc, NULL, &err) : motor_read_eng(p, 0, &mc, NULL, &err);
		if (rc == 0) {
			accepted++;
			CHECK(mc.n > 0);
			for (size_t i = 1; i < mc.n; i++)
				CHECK(mc.t_s[i] > mc.t_s[i - 1]);
			motor_curve_free(&mc);
		} else {
			rejected++;
			CHECK_MSG(strncmp(err.msg, p, strlen(p)) == 0, "message '%s' does not name the file",
				  err.msg);
			CHECK(mc.t_s == NULL);
		}
	}
	CHECK(accepted > 0 && rejected > 0);
}

TEST(fuzz_eng_reader)
{
	fuzz_reader(test_fixture("motors/AeroTech_F32T.eng"), "fuzz.eng", 0);
}

TEST(fuzz_rse_reader)
{
	fuzz_reader(test_fixture("rse/test_two_engines.rse"), "fuzz.rse", 1);
}

/* ---- real files: what ThrustCurve, Cesaroni and openMotor write ------------ */

/*
 * The header is the first line that is not a comment, whatever it starts
 * with (OpenRocket's RASP loader): Cesaroni's "129G79-13A", the
 * fractional "1/2A6", openMotor's "244H95". Before, a name starting with
 * a digit was read as a data line and every such file failed.
 */
TEST(headers_that_start_with_a_digit)
{
	static const char *const names[] = { "129G79-13A", "1/2A6", "244H95", "0.5A" };
	for (size_t i = 0; i < AD_ARRAY_SIZE(names); i++) {
		char text[256];
		struct motor_curve m;
		struct ad_error err = TEST_ERROR;
		const char *p = test_tmp_path("digit.eng");
		snprintf(text, sizeof(text),
			 "; a comment\n%s 29 124 6-10-14-P 0.0625 0.1185 CTI\n0.1 100\n1.5 0\n;\n",
			 names[i]);
		test_write_file(p, text);
		CHECK_MSG(motor_read_eng(p, 0, &m, NULL, &err) == 0, "%s: %s", names[i], err.msg);
		CHECK_STR(m.name, names[i]);
		CHECK_STR(m.delays, "6-10-14-P");
		CHECK_STR(m.manufacturer, "CTI");
		CHECK_INT(m.n, 2);
		motor_curve_free(&m);
	}
	/* two motors, the second one's name a digit too: the ';' line ends the first */
	struct motor_curve m;
	size_t count = 0;
	struct ad_error err = TEST_ERROR;
	test_write_file(test_tmp_path("two.eng"),
			"129G79-13A 29 124 13 0.0625 0.1185 CTI\n0.1 100\n1.5 0\n;\n"
			"; second\n244H95 38 200 P 0.12 0.3 openMotor\n0.05 200\n1.2 0\n");
	CHECK_INT(motor_read_eng(test_tmp_path("two.eng"), 1, &m, &count, &err), 0);
	CHECK_INT(count, 2);
	CHECK_STR(m.name, "244H95");
	CHECK_STR(m.comment, "second");
	motor_curve_free(&m);
}

/* Delay lists mixing numbers and P, in the .eng reader and writer and in .rse. */
TEST(mixed_delays_read_and_written)
{
	struct motor_curve m, back;
	struct ad_error err = TEST_ERROR;
	double t[] = { 0.1, 1.0, 1.5 }, f[] = { 100, 80, 0 };
	char text[4096];

	motor_curve_init(&m);
	fill_header(&m);
	ad_strlcpy(m.delays, "6-10-14-P", sizeof(m.delays));
	m.n = 3;
	m.t_s = t;
	m.f_n = f;
	CHECK_INT(motor_write_eng(test_tmp_path("mixed.eng"), &m, &err), 0);
	CHECK_INT(motor_read_eng(test_tmp_path("mixed.eng"), 0, &back, NULL, &err), 0);
	CHECK_STR(back.delays, "6-10-14-P");
	motor_curve_free(&back);
	CHECK_INT(curve_write_rse(test_tmp_path("mixed.rse"), &m, &err), 0);
	FILE *fp = fopen(test_tmp_path("mixed.rse"), "r");
	size_t got = fread(text, 1, sizeof(text) - 1, fp);
	text[got] = '\0';
	fclose(fp);
	CHECK(strstr(text, "delays=\"6,10,14,1000\"") != NULL);	/* RockSim's plugged */
	CHECK_INT(motor_read_rse(test_tmp_path("mixed.rse"), 0, &back, NULL, &err), 0);
	CHECK_STR(back.delays, "6-10-14-P");
	motor_curve_free(&back);
	CHECK(!strstr(text, " Type="));	/* unknown type: no attribute */
	/* OpenRocket's delay separators and words read; the writer wants '-' */
	test_write_file(test_tmp_path("commas.eng"), "F32 24 124 5,10,plugged .0377 .0695 RV\n0.1 5\n1 0\n");
	unsigned w0 = test_log()->warnings;
	CHECK_INT(motor_read_eng(test_tmp_path("commas.eng"), 0, &back, NULL, &err), 0);
	CHECK_INT(test_log()->warnings, w0);
	CHECK_STR(back.delays, "5,10,plugged");
	motor_curve_free(&back);
	ad_strlcpy(m.delays, "5-100", sizeof(m.delays));	/* OpenRocket drops a delay >= 99 */
	CHECK_INT(motor_write_eng(test_tmp_path("bad-delay.eng"), &m, &err), AD_ERR_ARG);
}

/* .rse Type: OpenRocket's three words written; read: those, RockSim's "reload", ThrustCurve's "SU". */
TEST(rse_motor_types)
{
	static const struct {
		const char *given, *written;
	} types[] = { { "SU", "single-use" }, { "single-use", "single-use" },
		      { "reload", "reloadable" }, { "reloadable", "reloadable" },
		      { "hybrid", "hybrid" } };
	double t[] = { 0.1, 1.0, 1.5 }, f[] = { 100, 80, 0 };
	for (size_t i = 0; i < AD_ARRAY_SIZE(types); i++) {
		struct motor_curve m, back;
		struct ad_error err = TEST_ERROR;
		char path[64], want[64];
		motor_curve_init(&m);
		fill_header(&m);
		ad_strlcpy(m.type, types[i].given, sizeof(m.type));
		m.n = 3;
		m.t_s = t;
		m.f_n = f;
		snprintf(path, sizeof(path), "type-%zu.rse", i);
		CHECK_INT(curve_write_rse(test_tmp_path(path), &m, &err), 0);
		char *text = test_read_file(test_tmp_path(path), NULL);
		snprintf(want, sizeof(want), " Type=\"%s\"", types[i].written);
		CHECK_MSG(text && strstr(text, want), "%s: no %s", types[i].given, want);
		free(text);
		CHECK_INT(motor_read_rse(test_tmp_path(path), 0, &back, NULL, &err), 0);
		CHECK_STR(back.type, types[i].written);
		motor_curve_free(&back);
	}
	/* a Type OpenRocket does not know is read as unknown, with a warning */
	struct motor_curve back;
	struct ad_error err = TEST_ERROR;
	unsigned w0 = test_log()->warnings;
	test_write_file(test_tmp_path("sugar.rse"),
			"<engine-database><engine-list><engine code=\"A8\" Type=\"sugar\" dia=\"18\" "
			"len=\"70\" initWt=\"16\" propWt=\"3\"><data><eng-data t=\"0.1\" f=\"5\"/>"
			"<eng-data t=\"1\" f=\"0\"/></data></engine></engine-list></engine-database>\n");
	CHECK_INT(motor_read_rse(test_tmp_path("sugar.rse"), 0, &back, NULL, &err), 0);
	CHECK_STR(back.type, "");
	CHECK(test_log()->warnings > w0);
	motor_curve_free(&back);
}

/* An .rse engine around given text (a comment and an encoding declaration). */
static const char *rse_with(const char *name, const char *decl, const char *comment)
{
	static char text[2048];
	snprintf(text, sizeof(text),
		 "%s<engine-database><engine-list><engine code=\"A8\" mfg=\"E\" dia=\"18\" "
		 "len=\"70\" initWt=\"16\" propWt=\"3\"><comments>%s</comments><data>"
		 "<eng-data t=\"0\" f=\"0\"/><eng-data t=\"0.1\" f=\"5\"/><eng-data t=\"1\" f=\"0\"/>"
		 "</data></engine></engine-list></engine-database>\n", decl, comment);
	test_write_file(test_tmp_path(name), text);
	return test_tmp_path(name);
}

/* What an XML reader must do, done by expat: entities, encodings, and refusing entity bombs. */
TEST(rse_xml_as_xml_readers_must)
{
	struct motor_curve m;
	struct ad_error err = TEST_ERROR;

	/* character references of every range, predefined entities, CDATA */
	CHECK_INT(motor_read_rse(rse_with("ent.rse", "", "&#233;&#x20AC;&#x1F680;&lt;&amp;"
					  "<![CDATA[<raw> & ]]>"), 0, &m, NULL, &err), 0);
	CHECK_STR(m.comment, "\xc3\xa9\xe2\x82\xac\xf0\x9f\x9a\x80<&<raw> &");
	CHECK_INT(m.n, 2);	/* the explicit (0,0) dropped */
	motor_curve_free(&m);
	/* undeclared 8-bit text is ISO-8859-1; declared windows-1252 has the euro sign at 0x80 */
	CHECK_INT(motor_read_rse(rse_with("latin1.rse", "", "20 \xb0" "C"), 0, &m, NULL, &err), 0);
	CHECK_STR(m.comment, "20 \xc2\xb0" "C");
	motor_curve_free(&m);
	CHECK_INT(motor_read_rse(rse_with("cp1252.rse",
					  "<?xml version=\"1.0\" encoding=\"windows-1252\"?>",
					  "\x80 5"), 0, &m, NULL, &err), 0);
	CHECK_STR(m.comment, "\xe2\x82\xac 5");
	motor_curve_free(&m);
	/* UTF-16 with its byte-order mark */
	{
		const char *u8 = rse_with("u8.rse", "", "x");
		char *text = test_read_file(u8, NULL);
		size_t n = strlen(text);
		FILE *fp = fopen(test_tmp_path("u16.rse"), "wb");
		fputc(0xFF, fp);
		fputc(0xFE, fp);
		for (size_t i = 0; i < n; i++) {
			fputc(text[i], fp);
			fputc(0, fp);
		}
		fclose(fp);
		free(text);
		CHECK_MSG(motor_read_rse(test_tmp_path("u16.rse"), 0, &m, NULL, &err) == 0, "%s",
			  err.msg);
		CHECK_STR(m.name, "A8");
		motor_curve_free(&m);
	}
	/* an unknown entity, an unknown encoding, a billion laughs */
	CHECK_INT(motor_read_rse(rse_with("undef.rse", "", "&nope;"), 0, &m, NULL, &err),
		  AD_ERR_FORMAT);
	CHECK(strstr(err.msg, "malformed XML: undefined entity") != NULL);
	CHECK_INT(motor_read_rse(rse_with("enc.rse", "<?xml version=\"1.0\" encoding=\"x-martian\"?>",
					  "x"), 0, &m, NULL, &err), AD_ERR_FORMAT);
	CHECK(strstr(err.msg, "encoding") != NULL);
	CHECK_INT(motor_read_rse(rse_with("lol.rse",
					  "<!DOCTYPE engine-database [<!ENTITY a \"aaaaaaaaaa\">"
					  "<!ENTITY b \"&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;\">]>", "&b;"),
				 0, &m, NULL, &err), AD_ERR_FORMAT);
	CHECK_MSG(strstr(err.msg, ":1: entity declaration <!ENTITY a") != NULL, "%s", err.msg);
	CHECK_INT(motor_read_rse(rse_with("ext.rse",
					  "<!DOCTYPE e [<!ENTITY x SYSTEM \"/etc/passwd\">]>", "&x;"),
				 0, &m, NULL, &err), AD_ERR_FORMAT);
	CHECK(strstr(err.msg, "entity declaration") != NULL);
}
