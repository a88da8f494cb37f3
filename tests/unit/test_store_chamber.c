/*
 * test_store_chamber.c - the database's custom-motor tables
 * (analysis/db/store_chamber.c): a static test with its chamber figures
 * round-trips in one transaction and goes with its test; a propellant is
 * stored, found, refused twice without replace, replaced with it, linked
 * to its tests, and refused with a bad name or law.
 */
#include "tests/test.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "analysis/db/store.h"
#include "analysis/db/store_chamber.h"
#include "analysis/thrust.h"
#include "common/format/motor.h"
#include "common/util.h"

static struct store *open_db(const char *name)
{
	struct store *st = NULL;
	struct ad_error err = TEST_ERROR;
	char path[512];

	snprintf(path, sizeof path, "%s/%s", test_tmpdir(), name);
	CHECK_MSG(store_open(path, &st, &err) == 0, "%s", err.msg);
	return st;
}

/* A stored static test (with its chamber row when c != NULL); its id. */
static int64_t add_test(struct store *st, const struct store_test_chamber *c)
{
	static double t[] = { 0.5, 1.0, 2.0, 2.5 }, f[] = { 400, 400, 400, 0 };
	struct motor_curve m;
	struct thrust_result r;
	struct thrust_options o;
	struct store_provenance p = { 0 };
	char options[2048];
	struct ad_error err = TEST_ERROR;
	char run[512];
	int64_t id = 0;

	snprintf(run, sizeof run, "%s/run.csv", test_tmpdir());
	test_write_file(run, "abc");
	motor_curve_init(&m);
	m.n = 4;
	m.t_s = t;
	m.f_n = f;
	memset(&r, 0, sizeof r);
	r.total_impulse_ns = 800;
	r.isp_s = r.stand_frequency_hz = NAN;
	ad_strlcpy(r.impulse_class, "I", sizeof r.impulse_class);
	ad_strlcpy(r.designation, "I400", sizeof r.designation);
	thrust_options_default(&o);
	CHECK(thrust_options_json(&o, options, sizeof options, &err) == 0);
	p.run_path = run;
	p.options = options;
	CHECK_MSG(store_add_chamber_test(st, "KNSU 44", &m, &r, &p, c, &id, &err) == 0, "%s",
		  err.msg);
	return id;
}

TEST(chamber_test_round_trip)
{
	struct store *st = open_db("chamber.db");
	struct store_test_chamber c, got;
	struct ad_error err = TEST_ERROR;
	int64_t id, bare;

	if (!st)
		return;
	store_test_chamber_init(&c);
	ad_strlcpy(c.pressure_column, "chamber_pa", sizeof c.pressure_column);
	ad_strlcpy(c.pressure_reference, "absolute", sizeof c.pressure_reference);
	ad_strlcpy(c.grain, "bates:44,18,72,2", sizeof c.grain);
	c.ambient_pa = 95000;
	c.throat_mm = 9;
	c.prop_mass_kg = 0.328;
	c.cstar_mps = 917.3;
	c.kn_initial = 207.6;
	id = add_test(st, &c);
	CHECK(id > 0);
	CHECK(store_get_test_chamber(st, id, &got, &err) == 0);
	CHECK_STR(got.pressure_column, "chamber_pa");
	CHECK_STR(got.pressure_reference, "absolute");
	CHECK_STR(got.grain, "bates:44,18,72,2");
	CHECK_NEAR(got.ambient_pa, 95000, 0);
	CHECK_NEAR(got.throat_mm, 9, 0);
	CHECK(isnan(got.exit_mm) && isnan(got.kn_peak));
	CHECK_NEAR(got.cstar_mps, 917.3, 0);
	CHECK_STR(got.run_sha256, "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
	CHECK(strstr(got.run_path, "run.csv") != NULL);
	CHECK(strstr(got.motor_name, "KNSU 44") != NULL);
	/* a test without a chamber row, and none at all */
	bare = add_test(st, NULL);
	CHECK_INT(store_get_test_chamber(st, bare, &got, &err), AD_ERR_NOTFOUND);
	CHECK(strstr(err.msg, "no chamber figures") != NULL);
	CHECK_INT(store_get_test_chamber(st, 9999, &got, &err), AD_ERR_NOTFOUND);
	CHECK(strstr(err.msg, "no static test #9999") != NULL);
	/* a bad reference fails the whole transaction: no test is left */
	ad_strlcpy(c.pressure_reference, "sealed", sizeof c.pressure_reference);
	{
		struct store_static_test *tests = NULL;
		size_t n0 = 0, n1 = 0;
		CHECK(store_list_static_tests(st, &tests, &n0, &err) == 0);
		free(tests);
		CHECK(add_test(st, NULL) > 0);	/* n0 + 1 */
		struct motor_curve m;
		struct thrust_result r;
		double t[] = { 1, 2 }, f[] = { 1, 0 };
		motor_curve_init(&m);
		m.n = 2, m.t_s = t, m.f_n = f;
		memset(&r, 0, sizeof r);
		CHECK(store_add_chamber_test(st, "KNSU 44", &m, &r, NULL, &c, NULL, &err) ==
		      AD_ERR_ARG);
		CHECK(store_list_static_tests(st, &tests, &n1, &err) == 0);
		free(tests);
		CHECK_INT(n1, n0 + 1);
	}
	/* the chamber row goes with its test */
	CHECK(store_remove(st, STORE_REC_TEST, id, &err) == 0);
	CHECK_INT(store_get_test_chamber(st, id, &got, &err), AD_ERR_NOTFOUND);
	store_close(st);
}

TEST(propellant_put_find_replace)
{
	struct store *st = open_db("prop.db");
	struct store_propellant p, got;
	struct ad_error err = TEST_ERROR;
	int64_t id = 0, id2 = 0, t1, t2;

	if (!st)
		return;
	t1 = add_test(st, NULL);
	t2 = add_test(st, NULL);
	memset(&p, 0, sizeof p);
	ad_strlcpy(p.name, "KNSU (Nakka)", sizeof p.name);
	p.a = 1.0073e-4;
	p.n = 0.319;
	p.a_stderr = 8e-7;
	p.n_stderr = 5e-4;
	p.cov_ln_a_n = -1e-5;
	p.p_min_pa = 2.4e6;
	p.p_max_pa = 7.6e6;
	p.density_kg_m3 = 1800;
	p.cstar_mps = NAN;
	ad_strlcpy(p.sources, "a.csv?throat_mm=8\ntest:1", sizeof p.sources);
	p.n_tests = 2;
	p.test_ids[0] = t1;
	p.test_ids[1] = t2;
	CHECK_MSG(store_put_propellant(st, &p, 0, &id, &err) == 0, "%s", err.msg);
	CHECK(id > 0);
	CHECK(store_find_propellant(st, "knsu (NAKKA)", &got, &err) == 0);
	CHECK_STR(got.name, "KNSU (Nakka)");
	CHECK_NEAR(got.a, 1.0073e-4, 0);
	CHECK_NEAR(got.n_stderr, 5e-4, 0);
	CHECK(isnan(got.cstar_mps));
	CHECK_STR(got.sources, "a.csv?throat_mm=8\ntest:1");
	CHECK_INT(got.n_tests, 2);
	CHECK_INT(got.test_ids[1], t2);
	CHECK_INT(store_put_propellant(st, &p, 0, &id2, &err), AD_ERR_ARG);
	CHECK(strstr(err.msg, "exists") != NULL);
	p.n = 0.32;
	p.n_tests = 1;
	CHECK(store_put_propellant(st, &p, 1, &id2, &err) == 0);
	CHECK(store_find_propellant(st, "KNSU (Nakka)", &got, &err) == 0);
	CHECK_NEAR(got.n, 0.32, 0);
	CHECK_INT(got.n_tests, 1);
	CHECK_INT(store_find_propellant(st, "KNDX", &got, &err), AD_ERR_NOTFOUND);
	/* bad names and laws */
	ad_strlcpy(p.name, "x'; DROP TABLE propellants; --", sizeof p.name);
	CHECK_INT(store_put_propellant(st, &p, 0, &id2, &err), AD_ERR_ARG);
	ad_strlcpy(p.name, "ok", sizeof p.name);
	p.n = 1.2;
	CHECK_INT(store_put_propellant(st, &p, 0, &id2, &err), AD_ERR_RANGE);
	p.n = 0.3;
	p.a = NAN;
	CHECK_INT(store_put_propellant(st, &p, 0, &id2, &err), AD_ERR_RANGE);
	store_close(st);
}

/*
 * A database of schema 4 (before the custom-motor tables) migrates to 5:
 * its static test is kept and has no chamber figures; the new tables take
 * a test and a propellant.
 */
TEST(migrates_a_version_4_file)
{
	static const char v4_test[] =
		"INSERT INTO motors (id, manufacturer, designation, source, created_utc)"
		" VALUES (1, 'Club', 'K1', 'measured', '2026');"
		"INSERT INTO thrust_curves (id, motor_id, source, format, points_sha256, n_points,"
		" created_utc) VALUES (1, 1, 'measured', 'static-test', 'x', 2, '2026');"
		"INSERT INTO static_tests (id, motor_id, curve_id, created_utc) VALUES (7, 1, 1, '2026');";
	struct ad_error err = TEST_ERROR;
	struct store_test_chamber c, got;
	struct store_propellant p;
	struct store *st = NULL;
	char path[512];
	int64_t id;

	snprintf(path, sizeof path, "%s/v4.db", test_tmpdir());
	CHECK_MSG(store_create_at_version(path, 4, v4_test, &err) == 0, "%s", err.msg);
	CHECK_MSG(store_open(path, &st, &err) == 0, "%s", err.msg);
	if (!st)
		return;
	CHECK_INT(store_schema_version(st), 5);
	CHECK_INT(store_get_test_chamber(st, 7, &got, &err), AD_ERR_NOTFOUND);
	CHECK(strstr(err.msg, "no chamber figures") != NULL);
	store_test_chamber_init(&c);
	c.throat_mm = 8;
	id = add_test(st, &c);
	CHECK(id > 7);
	CHECK(store_get_test_chamber(st, id, &got, &err) == 0);
	CHECK_NEAR(got.throat_mm, 8, 0);
	memset(&p, 0, sizeof p);
	ad_strlcpy(p.name, "KNDX", sizeof p.name);
	p.a = 8.875e-5;
	p.n = 0.319;
	p.p_min_pa = 1e6;
	p.p_max_pa = 5e6;
	p.n_tests = 2;
	p.test_ids[0] = 7;
	p.test_ids[1] = id;
	CHECK_MSG(store_put_propellant(st, &p, 0, NULL, &err) == 0, "%s", err.msg);
	CHECK(store_find_propellant(st, "kndx", &p, &err) == 0);
	CHECK_INT(p.n_tests, 2);
	store_close(st);
}
