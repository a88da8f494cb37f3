/*
 * The unit table (common/units.h) against NIST SP 811 (2008), appendix B:
 * the exact definitions (inch 0.0254 m, foot 0.3048 m, pound 0.45359237 kg,
 * g0 9.80665 m/s^2, atmosphere 101325 Pa) and the derived values it
 * prints (lbf 4.448 222 N, psi 6.894 757 kPa, ozf 0.278 013 9 N,
 * degree 1.745 329 E-02 rad, T/K = (t/degF + 459.67) / 1.8).
 */
#include "tests/test.h"

#include "common/units.h"
#include "common/util.h"

static double si_per(const char *sym, enum ad_quantity q)
{
	const struct ad_unit *u = ad_unit_find(sym, q);
	if (!u) {
		test_fail(__FILE__, __LINE__, "no unit '%s'", sym);
		return NAN;
	}
	return ad_unit_to_si(u, 1.0);
}

TEST(exact_factors_nist_sp811)
{
	/* exact by definition: equal to the last bit */
	CHECK(si_per("in", AD_Q_LENGTH) == 0.0254);
	CHECK(si_per("ft", AD_Q_LENGTH) == 0.3048);
	CHECK(si_per("mm", AD_Q_LENGTH) == 0.001);
	CHECK(si_per("lb", AD_Q_MASS) == 0.45359237);
	CHECK(si_per("oz", AD_Q_MASS) == 0.028349523125);
	CHECK(si_per("g", AD_Q_MASS) == 0.001);
	CHECK(si_per("kgf", AD_Q_FORCE) == 9.80665);
	CHECK(si_per("atm", AD_Q_PRESSURE) == 101325.0);
	CHECK(si_per("bar", AD_Q_PRESSURE) == 1e5);
	CHECK(si_per("ms", AD_Q_TIME) == 1e-3);
	CHECK(si_per("us", AD_Q_TIME) == 1e-6);
	/* lbf = 0.45359237 kg x 9.80665 m/s^2 = 4.4482216152605 N exactly */
	CHECK_REL(si_per("lbf", AD_Q_FORCE), 0.45359237 * 9.80665, 1e-16);
	CHECK(si_per("lbf", AD_Q_FORCE) == 4.4482216152605);
	CHECK_REL(si_per("ozf", AD_Q_FORCE), 0.2780138509537812, 1e-15);
	CHECK_NEAR(si_per("ozf", AD_Q_FORCE), 0.2780139, 5e-8);	/* SP 811's 7 digits */
	/* psi = lbf / in^2 = 6894.757293168 Pa (SP 811: 6.894 757 E+03) */
	CHECK_REL(si_per("psi", AD_Q_PRESSURE), 6894.757293168, 1e-13);
	CHECK_NEAR(si_per("psi", AD_Q_PRESSURE), 6894.757, 5e-4);
	CHECK_REL(si_per("deg", AD_Q_ANGLE), 1.745329251994330e-2, 1e-15);
	CHECK(si_per("gf", AD_Q_FORCE) == 9.80665e-3);
	/* temperatures: offsets, both ways */
	const struct ad_unit *c = ad_unit_find("degC", AD_Q_TEMPERATURE);
	const struct ad_unit *f = ad_unit_find("degF", AD_Q_TEMPERATURE);
	CHECK_NEAR(ad_unit_to_si(c, 20.0), 293.15, 1e-12);
	CHECK_NEAR(ad_unit_to_si(f, 32.0), 273.15, 1e-12);
	CHECK_NEAR(ad_unit_to_si(f, 212.0), 373.15, 1e-12);
	CHECK_NEAR(ad_unit_to_si(f, -40.0), ad_unit_to_si(c, -40.0), 1e-12);
	CHECK_NEAR(ad_unit_to_si(f, 0.0), 459.67 / 1.8, 1e-12);
	CHECK_NEAR(ad_unit_from_si(f, ad_unit_to_si(c, 37.0)), 98.6, 1e-12);
	/* the constants the rest of the suite uses are the table's */
	CHECK(AD_LBF_N == si_per("lbf", AD_Q_FORCE));
	CHECK(AD_FT_M == si_per("ft", AD_Q_LENGTH));
	CHECK(AD_PSI_PA == si_per("psi", AD_Q_PRESSURE));
}

/* Every unit converts to SI and back to itself, and has an SI first of its quantity. */
TEST(round_trip_and_si_units)
{
	static const char *const si[AD_Q_COUNT] = { "N", "s", "rad", "m", "kg", "Pa", "K" };
	const struct ad_unit *u;
	for (size_t i = 0; (u = ad_unit_at(i)); i++) {
		double v = 123.456;
		CHECK_REL(ad_unit_from_si(u, ad_unit_to_si(u, v)), v, 1e-14);
		CHECK(ad_unit_find(u->symbol, u->quantity) == u);
		CHECK(ad_quantity_name(u->quantity) != NULL);
	}
	for (int q = 0; q < AD_Q_COUNT; q++) {
		CHECK_STR(ad_unit_si((enum ad_quantity)q)->symbol, si[q]);
		CHECK(ad_quantity_from_name(ad_quantity_name((enum ad_quantity)q)) == q);
	}
	CHECK(ad_quantity_from_name("voltage") == AD_Q_ANY);
}

TEST(aliases_and_case)
{
	CHECK_STR(ad_unit_find("millis", AD_Q_ANY)->symbol, "ms");
	CHECK_STR(ad_unit_find("micros", AD_Q_TIME)->symbol, "us");
	CHECK_STR(ad_unit_find("\xc2\xb5s", AD_Q_TIME)->symbol, "us");
	CHECK_STR(ad_unit_find("grams", AD_Q_MASS)->symbol, "g");
	CHECK_STR(ad_unit_find("lbs", AD_Q_ANY)->symbol, "lb");
	CHECK_STR(ad_unit_find("inches", AD_Q_LENGTH)->symbol, "in");
	CHECK_STR(ad_unit_find("\xc2\xb0" "C", AD_Q_TEMPERATURE)->symbol, "degC");
	CHECK_STR(ad_unit_find("F", AD_Q_TEMPERATURE)->symbol, "degF");
	CHECK_STR(ad_unit_find("n", AD_Q_FORCE)->symbol, "N");
	CHECK_STR(ad_unit_find("KN", AD_Q_FORCE)->symbol, "kN");
	CHECK_STR(ad_unit_find("PSI", AD_Q_ANY)->symbol, "psi");
	CHECK_STR(ad_unit_find("mpa", AD_Q_PRESSURE)->symbol, "MPa");
	CHECK(ad_unit_find("furlong", AD_Q_ANY) == NULL);
	CHECK(ad_unit_find("kgf", AD_Q_LENGTH) == NULL);
	CHECK(ad_unit_find("", AD_Q_ANY) == NULL);
	CHECK(ad_unit_find(NULL, AD_Q_ANY) == NULL);
	double f;
	CHECK_INT(ad_unit_force_factor(ad_unit_find("grams", AD_Q_ANY), &f), 0);
	CHECK(f == 1e-3 * 9.80665);
	CHECK_INT(ad_unit_force_factor(ad_unit_find("lbs", AD_Q_ANY), &f), 0);
	CHECK_REL(f, 4.4482216152605, 1e-15);
	CHECK_INT(ad_unit_force_factor(ad_unit_find("mm", AD_Q_ANY), &f), AD_ERR_ARG);
	/* the util wrappers are the table */
	CHECK_INT(ad_force_unit_factor("LBF", &f), 0);
	CHECK(f == AD_LBF_N);
	CHECK_INT(ad_time_unit_factor("millis", &f), 0);
	CHECK(f == 1e-3);
	CHECK_INT(ad_force_unit_factor("kg", &f), AD_ERR_ARG);	/* a rig's force unit is a force */
	char list[128];
	CHECK_STR(ad_unit_list(AD_Q_FORCE, "|", list, sizeof(list)), "N|kN|lbf|kgf|gf");
	CHECK_STR(ad_unit_list(AD_Q_ANGLE, "|", list, sizeof(list)), "deg|rad");
	CHECK_STR(ad_unit_list(AD_Q_TIME, "|", list, sizeof(list)), "s|ms|us");
}

TEST(values_with_unit_suffix)
{
	static const struct {
		const char *text;
		enum ad_quantity q;
		double si;
		const char *unit;
	} good[] = {
		{ "62mm", AD_Q_LENGTH, 0.062, "mm" },
		{ "2.4in", AD_Q_LENGTH, 2.4 * 0.0254, "in" },
		{ " 2.4 inches ", AD_Q_LENGTH, 2.4 * 0.0254, "in" },
		{ "5 kgf", AD_Q_FORCE, 5 * 9.80665, "kgf" },
		{ "5kg", AD_Q_FORCE, 5 * 9.80665, "kg" },	/* a weight */
		{ "300psi", AD_Q_PRESSURE, 300 * 6894.757293168361, "psi" },
		{ "20degC", AD_Q_TEMPERATURE, 293.15, "degC" },
		{ "-40 \xc2\xb0" "F", AD_Q_TEMPERATURE, 233.15, "degF" },
		{ "68F", AD_Q_TEMPERATURE, 293.15, "degF" },
		{ "1.5e3 ms", AD_Q_TIME, 1.5, "ms" },
		{ "+.5ft", AD_Q_LENGTH, 0.1524, "ft" },
		{ "10deg", AD_Q_ANGLE, 10 * AD_PI / 180, "deg" },
		{ "2 lb", AD_Q_MASS, 0.90718474, "lb" },
	};
	for (size_t i = 0; i < AD_ARRAY_SIZE(good); i++) {
		struct ad_error err = TEST_ERROR;
		const struct ad_unit *u = NULL;
		double v = NAN;
		CHECK_MSG(ad_unit_parse_value(good[i].text, good[i].q, NULL, &v, &u, &err) == 0,
			  "'%s': %s", good[i].text, err.msg);
		CHECK_REL(v, good[i].si, 1e-14);
		CHECK(u && strcmp(u->symbol, good[i].unit) == 0);
	}
	/* no suffix: the default unit, or a demand for one */
	struct ad_error err = TEST_ERROR;
	double v;
	CHECK_INT(ad_unit_parse_value("62", AD_Q_LENGTH, ad_unit_find("mm", AD_Q_LENGTH), &v, NULL,
				      &err), 0);
	CHECK_NEAR(v, 0.062, 1e-17);
	CHECK_INT(ad_unit_parse_value("62", AD_Q_LENGTH, NULL, &v, NULL, &err), AD_ERR_ARG);
	CHECK(strstr(err.msg, "unit") && strstr(err.msg, "mm"));
	static const struct {
		const char *text, *why;
		enum ad_quantity q;
	} bad[] = {
		{ "5 kgf", "is a force unit, not a length unit", AD_Q_LENGTH },
		{ "62 furlong", "unknown length unit 'furlong'", AD_Q_LENGTH },
		{ "0x10mm", "unknown length unit", AD_Q_LENGTH },
		{ "inf mm", "expected a length", AD_Q_LENGTH },
		{ "nan", "expected a length", AD_Q_LENGTH },
		{ "1e400 mm", "out of range", AD_Q_LENGTH },
		{ "mm", "expected a length", AD_Q_LENGTH },
		{ "", "expected a force", AD_Q_FORCE },
		{ "20 mm", "not a temperature unit", AD_Q_TEMPERATURE },
	};
	for (size_t i = 0; i < AD_ARRAY_SIZE(bad); i++) {
		CHECK_INT(ad_unit_parse_value(bad[i].text, bad[i].q, ad_unit_si(bad[i].q), &v, NULL,
					      &err), AD_ERR_ARG);
		CHECK_MSG(strstr(err.msg, bad[i].why) != NULL, "'%s': '%s' lacks '%s'",
			  bad[i].text, err.msg, bad[i].why);
	}
}

TEST(unit_systems_and_prefs)
{
	enum ad_unit_system sys;
	struct ad_unit_prefs p;
	struct ad_error err = TEST_ERROR;

	CHECK_INT(ad_unit_system_parse("US", &sys), 0);
	CHECK(sys == AD_UNITS_US);
	CHECK_INT(ad_unit_system_parse("metric", &sys), AD_ERR_ARG);
	CHECK_STR(ad_unit_display(AD_Q_FORCE, AD_UNITS_SI, 0)->symbol, "N");
	CHECK_STR(ad_unit_display(AD_Q_FORCE, AD_UNITS_US, 0)->symbol, "lbf");
	CHECK_STR(ad_unit_display(AD_Q_LENGTH, AD_UNITS_SI, 1)->symbol, "mm");
	CHECK_STR(ad_unit_display(AD_Q_LENGTH, AD_UNITS_US, 1)->symbol, "in");
	CHECK_STR(ad_unit_display(AD_Q_LENGTH, AD_UNITS_US, 0)->symbol, "ft");
	CHECK_STR(ad_unit_display(AD_Q_MASS, AD_UNITS_US, 0)->symbol, "lb");
	CHECK_STR(ad_unit_display(AD_Q_PRESSURE, AD_UNITS_US, 0)->symbol, "psi");
	CHECK_STR(ad_unit_display(AD_Q_TEMPERATURE, AD_UNITS_US, 0)->symbol, "degF");
	for (int q = 0; q < AD_Q_COUNT; q++)
		for (int s = 0; s < 2; s++)
			CHECK(ad_unit_display((enum ad_quantity)q, (enum ad_unit_system)s, 0)->quantity == q);
	ad_unit_prefs_init(&p, AD_UNITS_SI);
	CHECK_INT(ad_unit_prefs_parse(&p, "us,force=N", &err), 0);
	CHECK_STR(ad_unit_prefs_get(&p, AD_Q_FORCE, 0)->symbol, "N");
	CHECK_STR(ad_unit_prefs_get(&p, AD_Q_LENGTH, 1)->symbol, "in");
	CHECK_INT(ad_unit_prefs_parse(&p, "length=mm", &err), 0);
	CHECK_STR(ad_unit_prefs_get(&p, AD_Q_LENGTH, 0)->symbol, "mm");
	CHECK_INT(ad_unit_prefs_parse(&p, "force=mm", &err), AD_ERR_ARG);
	CHECK(strstr(err.msg, "not a force unit") != NULL);
	CHECK_INT(ad_unit_prefs_parse(&p, "speed=knot", &err), AD_ERR_ARG);
	CHECK_INT(ad_unit_prefs_parse(&p, "imperial", &err), AD_ERR_ARG);
}

TEST(column_headers)
{
	static const struct {
		const char *header, *base, *unit;
	} cases[] = {
		{ "thrust_n", "thrust", "N" }, { "time_s", "time", "s" },
		{ "force_lbf", "force", "lbf" }, { "Force (N)", "Force", "N" },
		{ "t[ms]", "t", "ms" }, { "Time [ ms ]", "Time", "ms" },
		{ "millis", "", "ms" }, { "micros", "", "us" }, { "ms", "", "ms" },
		{ "us", "", "us" }, { "grams", "", "g" }, { "g", "", "g" }, { "kg", "", "kg" },
		{ "lbs", "", "lb" }, { "lbf", "", "lbf" }, { "N", "", "N" },
		{ "temp_c", "temp", "degC" }, { "chamber_pa", "chamber", "Pa" },
		{ "angle_deg", "angle", "deg" }, { "pc_psi", "pc", "psi" },
		{ "thrust_raw", "thrust_raw", NULL }, { "time", "time", NULL },
		{ "h", "h", NULL }, { "F", "F", NULL }, { "in", "in", NULL },
	};
	for (size_t i = 0; i < AD_ARRAY_SIZE(cases); i++) {
		char base[64];
		const struct ad_unit *u;
		ad_unit_split_column(cases[i].header, base, sizeof(base), &u);
		CHECK_MSG(strcmp(base, cases[i].base) == 0, "'%s': base '%s', want '%s'",
			  cases[i].header, base, cases[i].base);
		if (cases[i].unit)
			CHECK_MSG(u && strcmp(u->symbol, cases[i].unit) == 0, "'%s': unit %s, want %s",
				  cases[i].header, u ? u->symbol : "none", cases[i].unit);
		else
			CHECK_MSG(u == NULL, "'%s': unit %s, want none", cases[i].header, u->symbol);
	}
}
