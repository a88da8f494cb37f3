/* series_load: column and unit choice, SI conversion, errors. */
#include "tests/test.h"

#include <stdlib.h>

#include "common/util.h"
#include "common/format/series.h"

static int load(const char *fixture, const struct series_opts *o, struct series *s,
		struct ad_error *err)
{
	return series_load(test_fixture(fixture), o, s, err);
}

TEST(header_time_s_thrust_n_needs_no_options)
{
	struct series s;
	struct ad_error err = TEST_ERROR;

	CHECK_INT(load("foreign/time_s-thrust_n.csv", NULL, &s, &err), 0);
	CHECK_INT(s.n, 5);
	CHECK_NEAR(s.t_s[2], 0.002, 0);
	CHECK_NEAR(s.v[2], 21.0, 0);
	CHECK_NEAR(s.rate_hz, 1000.0, 1e-9);
	CHECK_STR(s.value_column, "thrust_n");
	series_free(&s);
}

TEST(bracket_units_tsv_crlf)
{
	struct series s;
	struct ad_error err = TEST_ERROR;

	CHECK_INT(load("foreign/hx711-ms-kgf.tsv", NULL, &s, &err), 0);
	CHECK_INT(s.n, 4);
	CHECK_NEAR(s.t_s[3], 0.006, 1e-15);
	CHECK_NEAR(s.v[1], 1.5 * AD_G0, 1e-12);	/* kgf -> N with g0 = 9.80665 */
	CHECK_NEAR(s.rate_hz, 500.0, 1e-9);
	series_free(&s);
}

TEST(headerless_needs_both_units)
{
	struct series s;
	struct ad_error err = TEST_ERROR;
	struct series_opts o = { .time_unit = "ms" };

	CHECK_INT(load("foreign/headerless-ms-gf.txt", NULL, &s, &err), AD_ERR_ARG);
	CHECK(strstr(err.msg, "--time-unit") && strstr(err.msg, "--force-unit"));
	CHECK_INT(load("foreign/headerless-ms-gf.txt", &o, &s, &err), AD_ERR_ARG);
	CHECK(strstr(err.msg, "--force-unit") && !strstr(err.msg, "--time-unit"));
	o.value_unit = "gf";
	CHECK_INT(load("foreign/headerless-ms-gf.txt", &o, &s, &err), 0);
	CHECK_INT(s.n, 4);
	CHECK_NEAR(s.t_s[1], 0.010, 1e-15);
	CHECK_NEAR(s.v[2], 400 * AD_G0 / 1000, 1e-12);
	CHECK_STR(s.value_column, "col2");
	series_free(&s);
	o.value_unit = "stone";
	CHECK_INT(load("foreign/headerless-ms-gf.txt", &o, &s, &err), AD_ERR_ARG);
	CHECK(strstr(err.msg, "'stone'") != NULL);
}

TEST(semicolon_microseconds_picks_by_name)
{
	struct series s;
	struct ad_error err = TEST_ERROR;

	/* index column first: the time column is found by its name t_us */
	CHECK_INT(load("foreign/semicolon-us.csv", NULL, &s, &err), 0);
	CHECK_STR(s.value_column, "load_n");
	CHECK_NEAR(s.t_s[3], 1500e-6, 1e-18);
	CHECK_NEAR(s.v[3], 4.0, 0);
	CHECK_NEAR(s.rate_hz, 2000.0, 1e-6);
	series_free(&s);
}

TEST(explicit_columns_and_units)
{
	struct series s;
	struct ad_error err = TEST_ERROR;
	struct series_opts o = { .time_col = "1", .value_col = "temp_c",
				 .quantity = "temperature" };

	/* column 1 ("index") has no time unit in its name */
	CHECK_INT(load("foreign/semicolon-us.csv", &o, &s, &err), AD_ERR_ARG);
	CHECK(strstr(err.msg, "'index'") && strstr(err.msg, "--time-unit"));
	o.time_col = "2";	/* by index; the unit still comes from its name t_us */
	CHECK_INT(load("foreign/semicolon-us.csv", &o, &s, &err), 0);
	CHECK_NEAR(s.v[2], 21, 0);
	series_free(&s);
	o.value_col = "nope";
	CHECK_INT(load("foreign/semicolon-us.csv", &o, &s, &err), AD_ERR_NOTFOUND);
	CHECK(strstr(err.msg, "'nope'") && strstr(err.msg, "index, t_us, load_n, temp_c"));
}

TEST(no_units_in_header)
{
	struct series s;
	struct ad_error err = TEST_ERROR;
	struct series_opts o = { .time_unit = "s", .value_unit = "lbf" };

	CHECK_INT(load("foreign/no-units.csv", NULL, &s, &err), AD_ERR_ARG);
	CHECK(strstr(err.msg, "'time'") && strstr(err.msg, "'force'"));
	CHECK(strstr(err.msg, "--time-unit s|ms|us and --force-unit N|kN|lbf|kgf|gf") != NULL);
	CHECK_INT(load("foreign/no-units.csv", &o, &s, &err), 0);
	CHECK_NEAR(s.v[2], 3 * AD_LBF_N, 1e-12);
	series_free(&s);
}

TEST(angle_degrees_to_radians)
{
	struct series s;
	struct ad_error err = TEST_ERROR;
	struct series_opts o = { .quantity = "angle" };

	CHECK_INT(load("foreign/angle-deg.csv", &o, &s, &err), 0);
	CHECK_NEAR(s.v[0], 10.0 * AD_PI / 180.0, 1e-15);
	CHECK_STR(s.value_column, "angle_deg");
	series_free(&s);
	o.value_unit = "rad";
	CHECK_INT(load("foreign/angle-deg.csv", &o, &s, &err), 0);	/* option wins */
	CHECK_NEAR(s.v[0], 10.0, 0);
	series_free(&s);
}

TEST(runfile_metadata_choice)
{
	struct series s;
	struct ad_error err = TEST_ERROR;
	struct series_opts o = { .quantity = "pressure" };

	CHECK_INT(load("runs/replay-2ch.csv", NULL, &s, &err), 0);
	CHECK_STR(s.value_column, "thrust_n");
	CHECK_INT(s.n, 1500);
	CHECK_NEAR(s.rate_hz, 1000, 0);
	CHECK_NEAR(s.t_s[0], -0.5, 0);
	/* row 10: raw 32768 + 370, written with enough decimals for one LSB */
	CHECK_NEAR(s.v[10], 0.25 + 98.0665 * (-10 + 33138 * 20.0 / 65535), 0.0005);
	CHECK(s.table->cols[2] == NULL);	/* the raw column was not parsed */
	CHECK_STR(table_meta(s.table, "channel.thrust.cal_date"), "2026-12-01");
	series_free(&s);
	CHECK_INT(load("runs/replay-2ch.csv", &o, &s, &err), 0);
	CHECK_STR(s.value_column, "chamber_pa");
	series_free(&s);
	o.quantity = "angle";
	CHECK_INT(load("runs/replay-2ch.csv", &o, &s, &err), AD_ERR_ARG);
	CHECK(strstr(err.msg, "cannot tell which column holds the angle") != NULL);
}

TEST(times_must_increase)
{
	struct series s;
	struct ad_error err = TEST_ERROR;
	char want[4200];

	CHECK_INT(load("corrupt/csv/time-duplicate.csv", NULL, &s, &err), AD_ERR_FORMAT);
	snprintf(want, sizeof(want), "%s:5: duplicate time 0.002",
		 test_fixture("corrupt/csv/time-duplicate.csv"));
	CHECK_MSG(strstr(err.msg, want) != NULL, "'%s' lacks '%s'", err.msg, want);
	CHECK_INT(load("corrupt/csv/time-decreasing.csv", NULL, &s, &err), AD_ERR_FORMAT);
	snprintf(want, sizeof(want), "%s:5: decreasing time 2",
		 test_fixture("corrupt/csv/time-decreasing.csv"));
	CHECK_MSG(strstr(err.msg, want) != NULL, "'%s' lacks '%s'", err.msg, want);
	CHECK_INT(load("corrupt/runfile/time-decreasing.csv", NULL, &s, &err), AD_ERR_FORMAT);
	snprintf(want, sizeof(want), "%s:8: decreasing time",
		 test_fixture("corrupt/runfile/time-decreasing.csv"));
	CHECK_MSG(strstr(err.msg, want) != NULL, "'%s' lacks '%s'", err.msg, want);
}

TEST(shared_arrays_only_two_columns)
{
	struct series s;
	struct ad_error err = TEST_ERROR;

	CHECK_INT(load("foreign/semicolon-us.csv", NULL, &s, &err), 0);
	CHECK(s.table->cols[3] == NULL && s.table->cols[0] == NULL);	/* not parsed */
	CHECK(s.t_s == s.table->cols[1]);	/* converted in place, no copy */
	CHECK_NEAR(s.table->cols[1][1], 500e-6, 1e-18);
	series_free(&s);
	series_free(&s);	/* twice is harmless */
}

/* Further columns, as they are in the file, in the same pass; a missing one is skipped. */
TEST(extra_columns_as_in_the_file)
{
	struct series s;
	struct ad_error err = TEST_ERROR;
	const char *extra[] = { "temp_c", "1", "missing" };
	struct series_opts o = { .extra_columns = extra, .n_extra_columns = 3 };

	CHECK_INT(load("foreign/semicolon-us.csv", &o, &s, &err), 0);
	CHECK(s.table->cols[3] != NULL && s.table->cols[0] != NULL);
	if (s.table->cols[3] && s.table->cols[0]) {
		CHECK_NEAR(s.table->cols[3][2], 21, 0);	/* degC as written */
		CHECK_NEAR(s.table->cols[0][3], 3, 0);
	}
	CHECK(s.t_s == s.table->cols[1]);
	CHECK_NEAR(s.v[3], 4.0, 0);
	series_free(&s);
}

TEST(median_rate_with_gap)
{
	struct series s;
	struct ad_error err = TEST_ERROR;
	char path[256];
	FILE *f;

	snprintf(path, sizeof(path), "%s/gap.csv", test_tmpdir());
	f = fopen(path, "w");
	fprintf(f, "time_ms,thrust_n\n");
	for (int i = 0; i < 100; i++)
		fprintf(f, "%d,%d\n", i < 50 ? i * 4 : 1000 + i * 4, i);	/* one 1 s gap */
	fclose(f);
	CHECK_INT(series_load(path, NULL, &s, &err), 0);
	CHECK_NEAR(s.rate_hz, 250.0, 1e-9);
	series_free(&s);
}

/* Found by fuzz_table: a "[ ms]" unit with blanks made an overlapping copy. */
TEST(fuzz_bracket_unit_with_blanks)
{
	struct series s;
	struct ad_error err = TEST_ERROR;
	int rc = load("corrupt/csv/fuzz-bracket-unit.csv", NULL, &s, &err);
	if (rc == 0)
		series_free(&s);
	CHECK(rc != 0);
	CHECK(strstr(err.msg, "fuzz-bracket-unit.csv") != NULL);
}

TEST(bracket_unit_with_blanks)
{
	struct series s;
	struct ad_error err = TEST_ERROR;
	char path[256];
	FILE *f;

	snprintf(path, sizeof(path), "%s/blank-unit.csv", test_tmpdir());
	f = fopen(path, "w");
	fputs("Time [ ms ],Thrust ( N )\n0,1\n5,2\n", f);
	fclose(f);
	CHECK_INT(series_load(path, NULL, &s, &err), 0);
	CHECK_NEAR(s.t_s[1], 0.005, 1e-15);
	series_free(&s);
}

/*
 * The header words loggers write, recognised through the unit table:
 * "millis,lbs" (a pound of load is a pound-force, 0.45359237 kg x g0 =
 * 4.4482216152605 N), HX711's "millis,grams" (a gram of load is g0/1000 N).
 */
TEST(logger_header_words)
{
	struct series s;
	struct ad_error err = TEST_ERROR;

	CHECK_INT(load("foreign/unknown-names.csv", NULL, &s, &err), 0);
	CHECK_STR(s.value_column, "lbs");
	CHECK_NEAR(s.t_s[1], 1e-3, 1e-18);
	CHECK_NEAR(s.v[1], 2 * 4.4482216152605, 1e-12);
	series_free(&s);
	CHECK_INT(load("foreign/hx711_f32t_80hz.csv", NULL, &s, &err), 0);
	CHECK_STR(s.value_column, "grams");
	CHECK_NEAR(s.t_s[0], 40.0, 0);
	CHECK_NEAR(s.v[0], 152.9 * 9.80665e-3, 1e-12);
	series_free(&s);
	static const struct {
		const char *header;
		double t1_s, v1_n;
	} cases[] = {
		{ "micros,N\n0,0\n250,2\n", 250e-6, 2 },
		{ "ms,kg\n0,0\n5,2\n", 5e-3, 2 * 9.80665 },
		{ "us,lbf\n0,0\n7,2\n", 7e-6, 2 * 4.4482216152605 },
		{ "time_s,force_lbf\n0,0\n1,2\n", 1, 2 * 4.4482216152605 },
		{ "Time (s),Thrust (N)\n0,0\n1,2\n", 1, 2 },
		{ "seconds,newtons\n0,0\n1,2\n", 1, 2 },
		{ "millis,g\n0,0\n3,2\n", 3e-3, 2 * 9.80665e-3 },
		{ "t_s,weight_oz\n0,0\n3,16\n", 3, 16 * 0.028349523125 * 9.80665 },
	};
	for (size_t i = 0; i < AD_ARRAY_SIZE(cases); i++) {
		const char *p = test_tmp_path("logger.csv");
		test_write_file(p, cases[i].header);
		CHECK_MSG(series_load(p, NULL, &s, &err) == 0, "'%s': %s", cases[i].header, err.msg);
		if (s.n != 2)
			continue;
		CHECK_REL(s.t_s[1], cases[i].t1_s, 1e-15);
		CHECK_REL(s.v[1], cases[i].v1_n, 1e-15);
		series_free(&s);
	}
	/* a bare "F" or "h" is a name, not a unit: no guessing */
	test_write_file(test_tmp_path("names.csv"), "h,F\n0,0\n1,2\n");
	CHECK_INT(series_load(test_tmp_path("names.csv"), NULL, &s, &err), AD_ERR_ARG);
	CHECK(strstr(err.msg, "--time-unit") != NULL);
}

/* A run file's channel unit must be a unit of its quantity (the reader refuses it). */
TEST(runfile_channel_unit_checked)
{
	struct series s;
	struct ad_error err = TEST_ERROR;
	const char *p = test_tmp_path("badunit.csv");

	test_write_file(p, "# aerodaq-run: 1\n# rate_hz: 100\n# channel.thrust.quantity: force\n"
			   "# channel.thrust.unit: furlong\n# channel.thrust.column: thrust_n\n"
			   "time_s,thrust_n\n0,1\n0.01,2\n# status: complete\n");
	CHECK_INT(series_load(p, NULL, &s, &err), AD_ERR_FORMAT);
	CHECK_MSG(strstr(err.msg, "'furlong' is not a force unit") != NULL, "%s", err.msg);
	test_write_file(p, "# aerodaq-run: 1\n# rate_hz: 100\n# channel.thrust.quantity: force\n"
			   "# channel.thrust.unit: lbf\n# channel.thrust.column: thrust_n\n"
			   "time_s,thrust_n\n0,1\n0.01,2\n# status: complete\n");
	CHECK_INT(series_load(p, NULL, &s, &err), 0);
	CHECK_NEAR(s.v[1], 2 * 4.4482216152605, 1e-12);
	CHECK_NEAR(s.rate_hz, 100, 0);
	series_free(&s);
}
