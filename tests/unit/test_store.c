/*
 * test_store.c - the store module: opening and refusing files,
 * migrations, lookups, imports (good and corrupt), provenance, removal
 * rules, unit conversion and curve statistics against closed forms.
 */
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "analysis/curve.h"
#include "common/format/motor.h"
#include "analysis/db/store.h"
#include "analysis/thrust.h"
#include "common/util.h"
#include "tests/test.h"

static char *fixture(const char *rel)
{
	return ad_strdup(test_fixture(rel));
}

/* A fresh database path in the test's scratch directory. */
static const char *db_path(const char *name)
{
	static char buf[8][512];
	static int i;
	char *p = buf[i++ % 8];

	snprintf(p, 512, "%s/%s", test_tmpdir(), name);
	unlink(p);
	return p;
}

static struct store *open_ok(const char *path)
{
	struct ad_error err = TEST_ERROR;
	struct store *st = NULL;
	int rc = store_open(path, &st, &err);

	CHECK_MSG(rc == 0, "store_open(%s): %s", path, rc ? err.msg : "");
	return st;
}

/* Whole file into memory (for byte-for-byte "untouched" checks). */


static struct store_counts counts(struct store *st)
{
	struct store_counts c;
	struct ad_error err = TEST_ERROR;

	memset(&c, 0, sizeof c);
	CHECK(store_count(st, &c, &err) == 0);
	return c;
}

static int counts_equal(const struct store_counts *a, const struct store_counts *b)
{
	return memcmp(a, b, sizeof *a) == 0;
}

/* Refusal: store_open fails mentioning why, and the bytes are unchanged. */
static void check_refused(const char *path, const char *why)
{
	struct ad_error err = TEST_ERROR;
	struct store *st = NULL;
	size_t n0 = 0, n1 = 0;
	char *before = test_read_file(path, &n0), *after;
	int rc = store_open(path, &st, &err);

	CHECK_INT(rc, AD_ERR_FORMAT);	/* bad input: exit status 2 */
	CHECK(st == NULL);
	CHECK_MSG(strstr(err.msg, why) != NULL, "message '%s' lacks '%s'", err.msg, why);
	CHECK_MSG(strstr(err.msg, "untouched") != NULL, "message '%s' lacks 'untouched'", err.msg);
	after = test_read_file(path, &n1);
	CHECK_MSG(before && after && n0 == n1 && memcmp(before, after, n0) == 0,
		  "%s was modified (%zu -> %zu bytes)", path, n0, n1);
	free(before);
	free(after);
	store_close(st);
}

/* ---- opening --------------------------------------------------------- */

TEST(open_creates_file_and_directories)
{
	char path[512];
	struct store *st;
	size_t n;
	char *bytes;

	snprintf(path, sizeof path, "%s/a/b/c/aerodaq.db", test_tmpdir());
	st = open_ok(path);
	if (!st)
		return;
	CHECK_INT(store_schema_version(st), STORE_SCHEMA_VERSION);
	CHECK_STR(store_path(st), path);
	store_close(st);
	bytes = test_read_file(path, &n);
	CHECK(bytes && n >= 100);
	if (bytes && n >= 100) {
		/* SQLite header: magic, application_id at 68 (big-endian) */
		CHECK(memcmp(bytes, "SQLite format 3", 16) == 0);
		CHECK_INT(((unsigned char)bytes[68] << 24 | (unsigned char)bytes[69] << 16 |
			   (unsigned char)bytes[70] << 8 | (unsigned char)bytes[71]),
			  STORE_APPLICATION_ID);
		/* WAL: file format read/write versions 2 (bytes 18, 19) */
		CHECK_INT(bytes[18], 2);
		CHECK_INT(bytes[19], 2);
	}
	free(bytes);
	/* Reopening an existing database works and keeps the version. */
	st = open_ok(path);
	if (st)
		CHECK_INT(store_schema_version(st), STORE_SCHEMA_VERSION);
	store_close(st);
}

TEST(open_empty_file_counts_as_new)
{
	const char *path = db_path("empty.db");
	struct store *st;

	test_write_file(path, "");
	st = open_ok(path);
	if (st)
		CHECK_INT(store_schema_version(st), STORE_SCHEMA_VERSION);
	store_close(st);
}

TEST(default_path_order)
{
	char buf[512];
	struct ad_error err = TEST_ERROR;

	setenv("AERODAQ_DB", "/x/explicit.db", 1);
	CHECK(store_default_path(buf, sizeof buf, &err) == 0);
	CHECK_STR(buf, "/x/explicit.db");
	unsetenv("AERODAQ_DB");
	setenv("XDG_DATA_HOME", "/x/data", 1);
	CHECK(store_default_path(buf, sizeof buf, &err) == 0);
	CHECK_STR(buf, "/x/data/aerodaq/aerodaq.db");
	/* a relative XDG_DATA_HOME is invalid by the XDG spec: ignored */
	setenv("XDG_DATA_HOME", "relative", 1);
	setenv("HOME", "/home/flier", 1);
	CHECK(store_default_path(buf, sizeof buf, &err) == 0);
	CHECK_STR(buf, "/home/flier/.local/share/aerodaq/aerodaq.db");
	unsetenv("XDG_DATA_HOME");
	CHECK(store_default_path(buf, sizeof buf, &err) == 0);
	CHECK_STR(buf, "/home/flier/.local/share/aerodaq/aerodaq.db");
}

TEST(refuses_text_file_untouched)
{
	char *p = fixture("corrupt/db/not-a-database.db");
	const char *copy = db_path("text.db");
	size_t n;
	char *b = test_read_file(p, &n);
	FILE *f = fopen(copy, "wb");

	fwrite(b, 1, n, f);
	fclose(f);
	check_refused(copy, "not an SQLite file");
	free(b);
	free(p);
}

TEST(refuses_other_application_untouched)
{
	const char *path = db_path("other.db");
	struct ad_error err = TEST_ERROR;

	/* an SQLite file with tables and another application_id */
	CHECK(store_create_at_version(path, 1, "PRAGMA application_id = 1234567;", &err) == 0);
	check_refused(path, "another application");
	/* and one with tables but no application_id at all */
	path = db_path("other0.db");
	CHECK(store_create_at_version(path, 1, "PRAGMA application_id = 0;", &err) == 0);
	check_refused(path, "another application");
}

TEST(refuses_newer_schema_untouched)
{
	const char *path = db_path("newer.db");
	struct ad_error err = TEST_ERROR;
	char sql[128];

	snprintf(sql, sizeof sql, "PRAGMA user_version = %d;", STORE_SCHEMA_VERSION + 1);
	CHECK(store_create_at_version(path, STORE_SCHEMA_VERSION, sql, &err) == 0);
	check_refused(path, "newer than this aerodaq");
}

/* Damage a page in the middle of a database with data: refused, untouched. */
TEST(refuses_corrupt_database_untouched)
{
	const char *path = db_path("corrupt.db");
	char *tc = fixture("db/thrustcurve-excerpt.json");
	struct store_import_result r;
	struct ad_error err = TEST_ERROR;
	struct store *st = open_ok(path);
	size_t n;
	char *b;
	int fd;

	if (!st)
		return;
	CHECK(store_import(st, tc, &r, &err) == 0);
	store_close(st);	/* checkpoints the WAL into the file */
	b = test_read_file(path, &n);
	CHECK_MSG(n >= 8 * 4096, "database only %zu bytes", n);
	/* overwrite the third page (a b-tree page) with garbage */
	fd = open(path, O_WRONLY);
	for (size_t i = 0; i < 4096; i++)
		b[2 * 4096 + i] = (char)(0xA5 ^ (i * 7));
	CHECK(pwrite(fd, b + 2 * 4096, 4096, 2 * 4096) == 4096);
	close(fd);
	check_refused(path, "corrupt");
	/* a truncated file is refused too */
	path = db_path("truncated.db");
	fd = open(path, O_WRONLY | O_CREAT, 0644);
	CHECK(write(fd, b, 4096 + 100) == 4096 + 100);
	close(fd);
	check_refused(path, "aerodaq database");
	free(b);
	free(tc);
}

/* ---- migrations ------------------------------------------------------ */

/* Rows as version 1 stored them (valid at every later version too): a
 * motor with a curve, a vehicle, a flight. */
static const char v1_rows[] =
	"INSERT INTO motors (id, manufacturer, designation, common_name, impulse_class,"
	" diameter_mm, length_mm, delays, prop_mass_kg, total_mass_kg, type, source,"
	" stated_average_thrust_n, stated_burn_time_s, created_utc)"
	" VALUES (1, 'AeroTech', 'I65', 'I65', 'I', 54, 235, '15', 0.378, 0.755, 'SU', 'mfr',"
	" 65, 10.8, '1992-04-01T00:00:00Z');"
	"INSERT INTO thrust_curves (id, motor_id, source, format, points_sha256, n_points,"
	" total_impulse_ns, created_utc) VALUES (1, 1, 'mfr', 'RASP', 'x', 2, 702, '1992');"
	"INSERT INTO thrust_points (curve_id, idx, time_s, thrust_n) VALUES (1, 0, 0.1, 65), (1, 1, 10.8, 0);"
	"INSERT INTO vehicles (id, name, diameter_m, empty_mass_kg, cd, cd_source, created_utc,"
	" updated_utc) VALUES (1, 'Hypersonic 2300', 0.062, 0.68, 0.48, 'flight', '1992', '1992');"
	"INSERT INTO flights (vehicle_id, motor_id, motor_name, apogee_m, apogee_error_pct,"
	" created_utc) VALUES (1, 1, 'I65-15', 3006, 1.2, '1992');";

TEST(migrates_from_every_earlier_version)
{
	for (int v = 1; v < STORE_SCHEMA_VERSION; v++) {
		char name[32];
		struct store_vehicle veh;
		struct store_motor m;
		struct store_flight *fl = NULL;
		struct motor_curve c;
		struct ad_error err = TEST_ERROR;
		struct store *st;
		size_t n = 0;
		const char *path;

		snprintf(name, sizeof name, "v%d.db", v);
		path = db_path(name);
		CHECK(store_create_at_version(path, v, v1_rows, &err) == 0);
		st = open_ok(path);
		if (!st)
			continue;
		CHECK_INT(store_schema_version(st), STORE_SCHEMA_VERSION);
		/* the old rows survive with their values; new columns unknown */
		CHECK(store_find_vehicle(st, "Hypersonic 2300", &veh, &err) == 0);
		CHECK_NEAR(veh.empty_mass_kg, 0.68, 0);
		CHECK_NEAR(veh.cd, 0.48, 0);
		CHECK(isnan(veh.inertia_kgm2) && isnan(veh.k1_m3) && isnan(veh.guide_length_m));
		CHECK(store_find_motor(st, "I65", &m, &err) == 0);
		CHECK_NEAR(m.average_thrust_n, 65, 0);
		CHECK_INT(m.n_curves, 1);
		CHECK(store_load_curve(st, m.id, 0, &c, &err) == 0);
		CHECK_INT(c.n, 2);
		CHECK(c.m_g == NULL);	/* v2 column, NULL for old points */
		motor_curve_free(&c);
		CHECK(store_list_flights(st, veh.id, &fl, &n, &err) == 0);
		CHECK_INT(n, 1);
		if (n == 1) {
			CHECK_NEAR(fl[0].apogee_m, 3006, 0);
			CHECK(isnan(fl[0].length_m));
			CHECK_INT(fl[0].motor_id, m.id);
		}
		free(fl);
		/* a v2 table works on the migrated file */
		{
			struct store_balance_run b;
			memset(&b, 0, sizeof b);
			b.airspeed_mps = 20;
			b.rho_kg_m3 = NAN;
			b.inertia_kgm2 = 0.05;
			b.k1_m3 = 0.011;
			b.k2_m4 = NAN;
			CHECK(store_add_balance_run(st, "Hypersonic 2300", &b, NULL, 1, NULL, &err) == 0);
			CHECK(store_find_vehicle(st, "Hypersonic 2300", &veh, &err) == 0);
			CHECK_NEAR(veh.inertia_kgm2, 0.05, 0);
		}
		store_close(st);
		/* and the migrated file opens again as current */
		st = open_ok(path);
		if (st)
			CHECK_INT(store_schema_version(st), STORE_SCHEMA_VERSION);
		store_close(st);
	}
}

/* ---- imports --------------------------------------------------------- */

static struct store *store_with_excerpt(const char *name)
{
	char *tc = fixture("db/thrustcurve-excerpt.json");
	struct store_import_result r;
	struct ad_error err = TEST_ERROR;
	struct store *st = open_ok(db_path(name));

	if (st) {
		int rc = store_import(st, tc, &r, &err);
		CHECK_MSG(rc == 0, "import: %s", err.msg);
		CHECK_INT(r.motors_added, 8);
		CHECK_INT(r.curves_added, 7);	/* K1000S has no samples */
		CHECK_STR(r.kind, "thrustcurve-db");
	}
	free(tc);
	return st;
}

TEST(thrustcurve_excerpt_values)
{
	struct store *st = store_with_excerpt("tc.db");
	struct store_motor m;
	struct store_curve *c = NULL;
	struct ad_error err = TEST_ERROR;
	size_t n = 0;

	if (!st)
		return;
	CHECK(store_find_motor(st, "AeroTech I65W", &m, &err) == 0);
	/* stated (certified) values, as thrustcurve-db gives them */
	CHECK_STR(m.designation, "I65W");
	CHECK_STR(m.common_name, "I65");
	CHECK_STR(m.impulse_class, "I");
	CHECK_STR(m.source, "cert");
	CHECK_STR(m.type, "SU");
	CHECK_STR(m.cert_org, "National Association of Rocketry");
	CHECK_NEAR(m.diameter_mm, 54, 0);
	CHECK_NEAR(m.length_mm, 235, 0);
	CHECK_NEAR(m.prop_mass_kg, 0.3697, 1e-12);
	CHECK_NEAR(m.total_mass_kg, 0.7616, 1e-12);
	CHECK_NEAR(m.total_impulse_ns, 630.5, 0);
	CHECK_NEAR(m.average_thrust_n, 76.33, 0);
	CHECK_NEAR(m.peak_thrust_n, 150.1, 0);
	CHECK_NEAR(m.burn_time_s, 8.26, 0);
	/* computed from the curve, kept apart: trapezoids of the 27 samples
	 * (computed independently with Python from the same JSON) */
	CHECK(store_motor_curves(st, m.id, &c, &n, &err) == 0);
	CHECK_INT(n, 1);
	if (n == 1) {
		CHECK_INT(c[0].n_points, 26);	/* (0,0) is implied */
		CHECK_NEAR(c[0].total_impulse_ns, 659.9347479999998, 1e-9);
		CHECK_NEAR(c[0].peak_thrust_n, 148.3, 0);
		CHECK_NEAR(c[0].burn_time_s, 8.643610190673426, 1e-9);
		CHECK_STR(c[0].impulse_class, "J");	/* 659.9 N s > 640: the file disagrees */
		CHECK_STR(c[0].format, "thrustcurve-db");
		CHECK_INT(strlen(c[0].file_sha256), 64);
		CHECK_NEAR(m.curve_total_impulse_ns, c[0].total_impulse_ns, 0);
	}
	free(c);
	/* delays in RASP form */
	CHECK(store_find_motor(st, "AeroTech K550W", &m, &err) == 0);
	CHECK_STR(m.delays, "6-8-10-12-14");
	CHECK_STR(m.type, "reload");
	store_close(st);
}

TEST(lookup_rules_and_ambiguity)
{
	struct store *st = store_with_excerpt("lookup.db");
	struct store_motor m, m2;
	struct ad_error err = TEST_ERROR;
	char idname[32];

	if (!st)
		return;
	/* common name shared by I65W and HP-I65W: listed, not guessed */
	CHECK_INT(store_find_motor(st, "I65", &m, &err), AD_ERR_AMBIGUOUS);
	CHECK(strstr(err.msg, "AeroTech I65W") && strstr(err.msg, "AeroTech HP-I65W"));
	CHECK_INT(store_find_motor(st, "K250", &m, &err), AD_ERR_AMBIGUOUS);
	CHECK(strstr(err.msg, "AeroTech K250W") && strstr(err.msg, "Loki Research K250-LW"));
	/* manufacturer + common name narrows it */
	CHECK(store_find_motor(st, "AeroTech K250", &m, &err) == 0);
	CHECK_STR(m.designation, "K250W");
	CHECK(store_find_motor(st, "Aerotech K550", &m, &err) == 0);	/* FIREBALLS spelling */
	CHECK_STR(m.designation, "K550W");
	/* designation, case-insensitive; abbreviation; full name with blanks */
	CHECK(store_find_motor(st, "i65w", &m, &err) == 0);
	CHECK_STR(m.designation, "I65W");
	CHECK(store_find_motor(st, "AT I65W", &m2, &err) == 0);
	CHECK_INT(m2.id, m.id);
	CHECK(store_find_motor(st, "Loki Research K250-LW", &m2, &err) == 0);
	CHECK_STR(m2.designation, "K250-LW");
	CHECK(store_find_motor(st, "HP-I65W", &m2, &err) == 0);
	CHECK(m2.id != m.id);
	/* a delay suffix is ignored when nothing else matches */
	CHECK(store_find_motor(st, "AeroTech K550W-10", &m2, &err) == 0);
	CHECK_STR(m2.designation, "K550W");
	/* by id */
	snprintf(idname, sizeof idname, "#%lld", (long long)m.id);
	CHECK(store_find_motor(st, idname, &m2, &err) == 0);
	CHECK_INT(m2.id, m.id);
	CHECK_INT(store_find_motor(st, "Z9", &m, &err), AD_ERR_NOTFOUND);
	CHECK(strstr(err.msg, "Z9") != NULL);
	store_close(st);
}

TEST(list_motors_order_and_filter)
{
	struct store *st = store_with_excerpt("list.db");
	struct store_motor_filter f = { 0 };
	struct store_motor *m = NULL;
	struct ad_error err = TEST_ERROR;
	size_t n = 0;

	if (!st)
		return;
	CHECK(store_list_motors(st, NULL, &m, &n, &err) == 0);
	CHECK_INT(n, 8);
	if (n == 8) {
		CHECK_STR(m[0].impulse_class, "A");	/* MICRO_MAXX_II first (smallest class) */
		CHECK_STR(m[n - 1].impulse_class, "K");
		for (size_t i = 1; i < n; i++)
			CHECK(strcmp(m[i - 1].impulse_class, m[i].impulse_class) <= 0);
	}
	free(m);
	f.impulse_class = "k";
	CHECK(store_list_motors(st, &f, &m, &n, &err) == 0);
	CHECK_INT(n, 4);	/* K550W, K250W, K250-LW, K1000S */
	free(m);
	f.impulse_class = NULL;
	f.manufacturer = "AT";
	CHECK(store_list_motors(st, &f, &m, &n, &err) == 0);
	CHECK_INT(n, 5);
	free(m);
	store_close(st);
}

TEST(reimport_adds_nothing)
{
	struct store *st = store_with_excerpt("reimport.db");
	char *tc = fixture("db/thrustcurve-excerpt.json");
	char copy[512];
	struct store_import_result r;
	struct store_counts c0, c1;
	struct ad_error err = TEST_ERROR;
	size_t n;
	char *b;
	FILE *f;

	if (!st)
		return;
	c0 = counts(st);
	CHECK(store_import(st, tc, &r, &err) == 0);
	CHECK(r.already_imported);
	c1 = counts(st);
	CHECK(counts_equal(&c0, &c1));
	/* the same motors in a file with other bytes: identity by motor and points */
	b = test_read_file(tc, &n);
	snprintf(copy, sizeof copy, "%s/excerpt-copy.json", test_tmpdir());
	f = fopen(copy, "wb");
	fputs("\n\n", f);
	fwrite(b, 1, n, f);
	fclose(f);
	CHECK(store_import(st, copy, &r, &err) == 0);
	CHECK(!r.already_imported);
	CHECK_INT(r.motors_added, 0);
	CHECK_INT(r.motors_skipped, 8);
	CHECK_INT(r.curves_added, 0);
	CHECK_INT(r.curves_skipped, 7);
	c1 = counts(st);
	CHECK_INT(c1.motors, c0.motors);
	CHECK_INT(c1.curves, c0.curves);
	CHECK_INT(c1.points, c0.points);
	CHECK_INT(c1.import_files, c0.import_files + 1);
	free(b);
	free(tc);
	store_close(st);
}

/* Every corrupt import file adds nothing and names file:line. */
TEST(corrupt_imports_add_nothing)
{
	static const struct {
		const char *file;
		const char *where;	/* "FILE:LINE" suffix expected in the message */
		const char *what;
	} cases[] = {
		{ "tcdb-syntax.json", "tcdb-syntax.json:5:", "malformed JSON" },
		{ "tcdb-bad-number.json", "tcdb-bad-number.json:10:", "'diameter'" },
		{ "tcdb-bad-samples.json", "tcdb-bad-samples.json:9:", "'samples'" },
		{ "tcdb-missing-designation.json", "tcdb-missing-designation.json:7:", "'designation'" },
		{ "tcdb-not-array.json", "tcdb-not-array.json:1:", "expected" },
		{ "records-unknown-key.ini", "records-unknown-key.ini:9:", "wingspan_m" },
		{ "records-bad-number.ini", "records-bad-number.ini:8:", "expected a number" },
		{ "records-out-of-range.ini", "records-out-of-range.ini:4:", "out of range" },
		{ "records-unknown-section.ini", "records-unknown-section.ini:5:", "[rocket]" },
		{ "records-unknown-vehicle.ini", "records-unknown-vehicle.ini:5:", "No Such Rocket" },
		{ "records-no-equals.ini", "records-no-equals.ini:3:", "key = value" },
		{ "records-key-before-section.ini", "records-key-before-section.ini:1:", "before any" },
		{ "eng-second-motor-bad.eng", "eng-second-motor-bad.eng:", "" },
	};
	struct store *st = store_with_excerpt("corrupt-import.db");

	if (!st)
		return;
	for (size_t i = 0; i < AD_ARRAY_SIZE(cases); i++) {
		char rel[128];
		char *path;
		struct store_import_result r;
		struct store_counts c0, c1;
		struct ad_error err = TEST_ERROR;
		int rc;

		snprintf(rel, sizeof rel, "corrupt/db/%s", cases[i].file);
		path = fixture(rel);
		c0 = counts(st);
		rc = store_import(st, path, &r, &err);
		CHECK_MSG(rc == AD_ERR_FORMAT, "%s: rc %d (%s)", cases[i].file, rc, err.msg);
		CHECK_MSG(strstr(err.msg, cases[i].where) != NULL, "%s: message '%s' lacks '%s'",
			  cases[i].file, err.msg, cases[i].where);
		CHECK_MSG(strstr(err.msg, cases[i].what) != NULL, "%s: message '%s' lacks '%s'",
			  cases[i].file, err.msg, cases[i].what);
		c1 = counts(st);
		CHECK_MSG(counts_equal(&c0, &c1), "%s added records", cases[i].file);
		CHECK(store_integrity_check(st, &err) == 0);
		free(path);
	}
	store_close(st);
}

TEST(import_eng_and_export_roundtrip)
{
	struct store *st = open_ok(db_path("eng.db"));
	char *eng = fixture("motors/AeroTech_J125W.eng");
	char out[512], out2[512];
	struct store_import_result r;
	struct store_motor m;
	struct motor_curve a, b;
	struct ad_error err = TEST_ERROR;

	if (!st)
		return;
	CHECK(store_set_import_source(st, "cert", &err) == 0);
	CHECK(store_import(st, eng, &r, &err) == 0);
	CHECK_INT(r.motors_added, 1);
	CHECK_STR(r.kind, "RASP");
	CHECK(store_find_motor(st, "AeroTech J125W", &m, &err) == 0);
	CHECK_STR(m.manufacturer_abbrev, "AT");
	CHECK_STR(m.common_name, "J125");
	CHECK_STR(m.source, "cert");
	/* exported through motor_write_eng, read back: same header and points */
	motor_curve_init(&a);
	motor_curve_init(&b);
	CHECK(motor_read_eng(eng, 0, &a, NULL, &err) == 0);
	CHECK(store_load_curve(st, m.id, 0, &b, &err) == 0);
	snprintf(out, sizeof out, "%s/J125W-out.eng", test_tmpdir());
	CHECK_MSG(motor_write_eng(out, &b, &err) == 0, "write: %s", err.msg);
	motor_curve_free(&b);
	motor_curve_init(&b);
	CHECK_MSG(motor_read_eng(out, 0, &b, NULL, &err) == 0, "re-read: %s", err.msg);
	CHECK_INT(b.n, a.n);
	for (size_t i = 0; i < a.n && i < b.n; i++) {
		CHECK_NEAR(b.t_s[i], a.t_s[i], 1e-9);
		CHECK_NEAR(b.f_n[i], a.f_n[i], 1e-9);
	}
	CHECK_NEAR(b.diameter_mm, a.diameter_mm, 0);
	CHECK_NEAR(b.prop_mass_kg, a.prop_mass_kg, 1e-9);
	CHECK_STR(b.delays, a.delays);
	motor_curve_free(&b);
	/* .rse too, and importing the .rse adds no motor: same identity */
	CHECK(store_load_curve(st, m.id, 0, &b, &err) == 0);
	snprintf(out2, sizeof out2, "%s/J125W-out.rse", test_tmpdir());
	CHECK_MSG(curve_write_rse(out2, &b, &err) == 0, "write rse: %s", err.msg);
	motor_curve_free(&b);
	CHECK_MSG(store_import(st, out2, &r, &err) == 0, "import rse: %s", err.msg);
	CHECK_INT(r.motors_added, 0);
	CHECK_STR(r.kind, "RockSim");
	motor_curve_free(&a);
	free(eng);
	store_close(st);
}

/* ---- records fixture (seed 000) ------------------------------------- */

TEST(seed000_fixture)
{
	struct store *st = open_ok(db_path("seed.db"));
	char *ini = fixture("db/seed000.ini");
	char *tc = fixture("db/thrustcurve-excerpt.json");
	struct store_import_result r;
	struct store_vehicle v;
	struct store_flight *fl = NULL;
	struct store_motor m;
	struct ad_error err = TEST_ERROR;
	size_t n = 0;

	if (!st)
		return;
	CHECK_MSG(store_import(st, ini, &r, &err) == 0, "%s", err.msg);
	CHECK_INT(r.vehicles_added, 8);
	CHECK_INT(r.flights_added, 9);
	CHECK_INT(r.motors_added, 2);
	CHECK(store_find_vehicle(st, "hypersonic 2300", &v, &err) == 0);
	CHECK(v.import_file_id > 0);	/* provenance: the records file (schema v3) */
	CHECK_NEAR(v.diameter_m, 0.0620, 0);
	CHECK_NEAR(v.empty_mass_kg, 0.680, 0);
	CHECK_NEAR(v.cd, 0.48, 0);
	CHECK(store_list_flights(st, v.id, &fl, &n, &err) == 0);
	CHECK_INT(n, 1);
	if (n == 1) {
		CHECK_NEAR(fl[0].apogee_m, 3006, 0);
		CHECK_NEAR(fl[0].apogee_error_pct, 1.2, 0);
		CHECK_NEAR(fl[0].site_altitude_m, 1220, 0);
		/* 100 deg F back from the stored Celsius: exact to rounding */
		CHECK_NEAR(fl[0].site_temperature_c * 9.0 / 5.0 + 32.0, 100.0, 1e-12);
		CHECK_NEAR(fl[0].delay_s, 15, 0);
		CHECK_INT(fl[0].import_file_id, v.import_file_id);
		CHECK(fl[0].motor_id > 0);
		CHECK(store_get_motor(st, fl[0].motor_id, &m, &err) == 0);
		CHECK_STR(m.designation, "I65");
		CHECK_NEAR(m.average_thrust_n, 65, 0);
		CHECK_NEAR(m.burn_time_s, 10.8, 0);
		CHECK_NEAR(m.total_mass_kg, 0.755, 0);
		CHECK_NEAR(m.prop_mass_kg, 0.378, 0);
		CHECK_STR(m.impulse_class, "I");
	}
	free(fl);
	/* FIREBALLS 001: converted to SI, originals kept in the note */
	CHECK(store_find_vehicle(st, "Ejaculator", &v, &err) == 0);
	CHECK_NEAR(v.diameter_m, 2.13 * 0.0254, 1e-15);
	CHECK(store_list_flights(st, v.id, &fl, &n, &err) == 0);
	CHECK_INT(n, 1);
	if (n == 1) {
		CHECK_NEAR(fl[0].apogee_m, 16376 * 0.3048, 1e-9);
		CHECK_NEAR(fl[0].liftoff_mass_kg, 18.00 * 0.45359237, 1e-12);
		CHECK_NEAR(fl[0].length_m, 84.0 * 0.0254, 1e-12);
		CHECK_NEAR(fl[0].site_altitude_m, 4000 * 0.3048, 1e-9);
		CHECK_NEAR(fl[0].apogee_error_pct, 13.6, 0);
		CHECK(strstr(fl[0].note, "apogee_ft 16376") != NULL);
		CHECK(strstr(fl[0].note, "liftoff_mass_lb 18.00") != NULL);
		CHECK_STR(fl[0].motor_name, "USR L1000-25");
		CHECK_INT(fl[0].motor_id, 0);	/* U.S. Rockets: no record */
	}
	free(fl);
	/* Starfinder flew twice */
	CHECK(store_find_vehicle(st, "Starfinder", &v, &err) == 0);
	CHECK(store_list_flights(st, v.id, &fl, &n, &err) == 0);
	CHECK_INT(n, 2);
	free(fl);
	/* importing ThrustCurve data afterwards links K550 and K250 */
	CHECK(store_import(st, tc, &r, &err) == 0);
	CHECK_INT(r.flights_linked, 2);
	CHECK(store_find_vehicle(st, "Swift", &v, &err) == 0);
	CHECK(store_list_flights(st, v.id, &fl, &n, &err) == 0);
	if (n == 1) {
		CHECK(store_get_motor(st, fl[0].motor_id, &m, &err) == 0);
		CHECK_STR(m.designation, "K550W");
	}
	free(fl);
	/* the fixture's I65 stays unique beside ThrustCurve's two I65s */
	CHECK(store_find_motor(st, "I65", &m, &err) == 0);
	CHECK_STR(m.source, "mfr");
	/* re-importing the fixture adds nothing */
	CHECK(store_import(st, ini, &r, &err) == 0);
	CHECK(r.already_imported);
	free(ini);
	free(tc);
	store_close(st);
}

/* ---- static tests and balance runs ---------------------------------- */

TEST(static_test_with_provenance)
{
	struct store *st = open_ok(db_path("static.db"));
	double t[] = { 0.5, 1.0, 2.0, 2.5 }, f[] = { 40, 40, 40, 0 };
	struct motor_curve c;
	struct thrust_result r;
	struct thrust_options o;
	struct store_provenance p = { 0 };
	struct store_static_test *tests = NULL;
	struct store_motor m;
	struct ad_error err = TEST_ERROR;
	char run[512];
	int64_t id = 0;
	size_t n = 0;

	if (!st)
		return;
	/* the run file is "abc": SHA-256 test vector of FIPS 180-2 */
	snprintf(run, sizeof run, "%s/run.csv", test_tmpdir());
	test_write_file(run, "abc");
	motor_curve_init(&c);
	ad_strlcpy(c.name, "G40", sizeof c.name);
	ad_strlcpy(c.manufacturer, "AT", sizeof c.manufacturer);
	c.diameter_mm = 29;
	c.length_mm = 124;
	ad_strlcpy(c.delays, "7", sizeof c.delays);
	c.prop_mass_kg = 0.05;
	c.total_mass_kg = 0.1;
	c.n = 4;
	c.t_s = t;
	c.f_n = f;
	memset(&r, 0, sizeof r);
	r.samples = 25000;
	r.rate_hz = 10000;
	r.total_impulse_ns = 80;
	r.window_impulse_ns = 79.5;
	r.burn_time_s = 2.0;
	r.average_thrust_n = 39.75;
	r.peak_thrust_n = 40;
	r.isp_s = NAN;
	r.stand_frequency_hz = NAN;
	ad_strlcpy(r.impulse_class, "F", sizeof r.impulse_class);
	ad_strlcpy(r.designation, "F40-7", sizeof r.designation);
	thrust_options_default(&o);
	p.run_path = run;
	p.command = "aerodaq thrust run.csv --store --motor 'Test F40'";
	p.rig = "50 kgf stand";
	CHECK_MSG(store_add_static_test(st, "Test F40", &c, &r, &o, &p, &id, &err) == 0, "%s",
		  err.msg);
	CHECK(id > 0);
	CHECK(store_list_static_tests(st, &tests, &n, &err) == 0);
	CHECK_INT(n, 1);
	if (n == 1) {
		CHECK_STR(tests[0].run_sha256,
			  "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
		CHECK_STR(tests[0].run_path, run);
		CHECK_STR(tests[0].rig, "50 kgf stand");
		CHECK(strstr(tests[0].command, "--store") != NULL);
		CHECK(strstr(tests[0].options, "\"tare_window_s\"") != NULL);
		CHECK_NEAR(tests[0].samples, 25000, 0);
		CHECK_NEAR(tests[0].average_thrust_n, 39.75, 0);
		CHECK(isnan(tests[0].isp_s));
		CHECK_STR(tests[0].designation, "F40-7");
		CHECK(strstr(tests[0].created_utc, "T") != NULL);
	}
	free(tests);
	/* the new motor is measured, header from the curve */
	CHECK(store_find_motor(st, "Test F40", &m, &err) == 0);
	CHECK_STR(m.source, "measured");
	CHECK_STR(m.manufacturer, "AeroTech");
	CHECK_STR(m.common_name, "F40");
	CHECK_NEAR(m.diameter_mm, 29, 0);
	CHECK_INT(m.n_curves, 1);
	/* computed from (0,0): 0.5*0.5*40 + 1.5*40 + 0.5*0.5*40 = 80 N s */
	CHECK_NEAR(m.curve_total_impulse_ns, 80, 1e-12);
	/* a second test of the same motor adds a curve, not a motor */
	f[1] = 50;
	CHECK(store_add_static_test(st, "Test F40", &c, &r, &o, &p, NULL, &err) == 0);
	CHECK(store_find_motor(st, "Test F40", &m, &err) == 0);
	CHECK_INT(m.n_curves, 2);
	CHECK_INT(counts(st).motors, 1);
	/* a missing run file stores nothing */
	p.run_path = "/nonexistent/run.csv";
	CHECK_INT(store_add_static_test(st, "Test F40", &c, &r, &o, &p, NULL, &err), AD_ERR_IO);
	CHECK_INT(counts(st).static_tests, 2);
	store_close(st);
}

TEST(static_test_ambiguous_name_stores_nothing)
{
	struct store *st = store_with_excerpt("static-amb.db");
	double t[] = { 1, 2 }, f[] = { 65, 0 };
	struct motor_curve c;
	struct thrust_result r;
	struct store_counts c0;
	struct ad_error err = TEST_ERROR;

	if (!st)
		return;
	motor_curve_init(&c);
	c.n = 2;
	c.t_s = t;
	c.f_n = f;
	memset(&r, 0, sizeof r);
	c0 = counts(st);
	CHECK_INT(store_add_static_test(st, "I65", &c, &r, NULL, NULL, NULL, &err), AD_ERR_AMBIGUOUS);
	CHECK(strstr(err.msg, "HP-I65W") != NULL);
	{
		struct store_counts c1 = counts(st);
		CHECK(counts_equal(&c0, &c1));
	}
	/* the exact name stores a curve on the certified motor */
	CHECK(store_add_static_test(st, "AeroTech I65W", &c, &r, NULL, NULL, NULL, &err) == 0);
	CHECK_INT(counts(st).curves, c0.curves + 1);
	CHECK_INT(counts(st).motors, c0.motors);
	store_close(st);
}

TEST(balance_run_updates_vehicle)
{
	struct store *st = open_ok(db_path("balance.db"));
	struct store_balance_run b, *runs = NULL;
	struct store_vehicle v;
	struct store_provenance p = { 0 };
	struct ad_error err = TEST_ERROR;
	size_t n = 0;

	if (!st)
		return;
	memset(&b, 0, sizeof b);
	b.airspeed_mps = 25;
	b.rho_kg_m3 = 1.2;
	b.natural_frequency_hz = 4.2;
	b.damping_ratio = 0.061;
	b.c1_nm_per_rad = 1.89;
	b.c2_nms_per_rad = 0.0162;
	b.inertia_kgm2 = 0.0027;
	b.k1_m3 = 0.0050;
	b.k2_m4 = 0.00108;
	b.coulomb_friction_rad = NAN;
	b.releases = 5;
	b.result_json = "{\"summary\":{\"damping_ratio\":0.061}}";
	p.command = "aerodaq damping run.csv --store --vehicle Dart";
	CHECK(store_add_balance_run(st, "Dart", &b, &p, 1, NULL, &err) == 0);
	CHECK(store_find_vehicle(st, "Dart", &v, &err) == 0);
	CHECK_INT(v.import_file_id, 0);
	CHECK_NEAR(v.inertia_kgm2, 0.0027, 0);
	CHECK_NEAR(v.k1_m3, 0.0050, 0);
	CHECK_NEAR(v.k2_m4, 0.00108, 0);
	CHECK(strstr(v.stability_source, "balance run #") != NULL);
	CHECK(store_list_balance_runs(st, v.id, &runs, &n, &err) == 0);
	CHECK_INT(n, 1);
	if (n == 1) {
		CHECK_NEAR(runs[0].damping_ratio, 0.061, 0);
		CHECK_NEAR(runs[0].releases, 5, 0);
		CHECK(isnan(runs[0].coulomb_friction_rad));
		CHECK(strstr(runs[0].command, "--vehicle Dart") != NULL);
	}
	free(runs);
	/* without update_vehicle the vehicle keeps its values */
	b.k1_m3 = 0.9;
	CHECK(store_add_balance_run(st, "Dart", &b, &p, 0, NULL, &err) == 0);
	CHECK(store_find_vehicle(st, "Dart", &v, &err) == 0);
	CHECK_NEAR(v.k1_m3, 0.0050, 0);
	/* the fitted Cd goes back on the vehicle */
	CHECK(store_set_vehicle_cd(st, v.id, 0.47954, "flight fit, 1 flight", &err) == 0);
	CHECK(store_find_vehicle(st, "Dart", &v, &err) == 0);
	CHECK_NEAR(v.cd, 0.47954, 0);
	CHECK_STR(v.cd_source, "flight fit, 1 flight");
	CHECK_INT(store_set_vehicle_cd(st, v.id, -1, "x", &err), AD_ERR_RANGE);
	store_close(st);
}

/* ---- removal --------------------------------------------------------- */

TEST(remove_refuses_to_orphan)
{
	struct store *st = store_with_excerpt("remove.db");
	char *ini = fixture("db/seed000.ini");
	struct store_import_result r;
	struct store_motor m;
	struct store_vehicle v;
	struct store_flight *fl = NULL;
	struct store_counts c0, c1;
	struct ad_error err = TEST_ERROR;
	size_t n = 0;

	if (!st)
		return;
	CHECK(store_import(st, ini, &r, &err) == 0);
	/* K550W is linked to the Swift's flight */
	CHECK(store_find_motor(st, "AeroTech K550W", &m, &err) == 0);
	c0 = counts(st);
	CHECK_INT(store_remove_motor(st, m.id, &err), AD_ERR_ARG);
	CHECK(strstr(err.msg, "1 flight(s)") != NULL);
	c1 = counts(st);
	CHECK(counts_equal(&c0, &c1));
	CHECK(store_find_vehicle(st, "Swift", &v, &err) == 0);
	CHECK_INT(store_remove_vehicle(st, v.id, &err), AD_ERR_ARG);
	CHECK(strstr(err.msg, "1 flight(s)") != NULL);
	/* remove the flight, then both go */
	CHECK(store_list_flights(st, v.id, &fl, &n, &err) == 0);
	CHECK_INT(n, 1);
	if (n == 1)
		CHECK(store_remove_flight(st, fl[0].id, &err) == 0);
	free(fl);
	CHECK(store_remove_vehicle(st, v.id, &err) == 0);
	CHECK(store_remove_motor(st, m.id, &err) == 0);
	c1 = counts(st);
	CHECK_INT(c1.motors, c0.motors - 1);
	CHECK_INT(c1.curves, c0.curves - 1);	/* its curve went with it */
	CHECK_INT(c1.points, c0.points - 26);	/* K550W: 27 samples, the (0,0) one implied */
	CHECK_INT(store_remove_motor(st, m.id, &err), AD_ERR_NOTFOUND);
	CHECK(store_integrity_check(st, &err) == 0);
	free(ini);
	store_close(st);
}

/* ---- concurrency ----------------------------------------------------- */

/* Two processes writing at once: both succeed (busy timeout), nothing lost. */
TEST(two_writers_lose_nothing)
{
	const char *path = db_path("two.db");
	struct store *st = open_ok(path);
	pid_t pid[2];
	int status;

	store_close(st);
	for (int k = 0; k < 2; k++) {
		pid[k] = fork();
		if (pid[k] == 0) {
			struct store *s2;
			struct ad_error err = TEST_ERROR;
			if (store_open(path, &s2, &err) < 0)
				_exit(10);
			for (int i = 0; i < 150; i++) {
				struct store_vehicle v;
				store_vehicle_init(&v);
				snprintf(v.name, sizeof v.name, "writer %d vehicle %d", k, i);
				v.diameter_m = 0.05 + 0.001 * i;
				if (store_add_vehicle(s2, &v, NULL, &err) < 0)
					_exit(11);
			}
			store_close(s2);
			_exit(0);
		}
	}
	for (int k = 0; k < 2; k++) {
		CHECK(waitpid(pid[k], &status, 0) == pid[k]);
		CHECK_MSG(WIFEXITED(status) && WEXITSTATUS(status) == 0, "writer %d: status %d", k,
			  status);
	}
	st = open_ok(path);
	if (st) {
		CHECK_INT(counts(st).vehicles, 300);
		store_close(st);
	}
}

/* ---- fields and statistics ------------------------------------------ */

TEST(field_table_conversions_and_bounds)
{
	struct store_vehicle v;
	struct store_flight f;
	struct ad_error err = TEST_ERROR;
	int conv = 0;

	store_vehicle_init(&v);
	store_flight_init(&f);
	CHECK(store_vehicle_set(&v, "diameter_in", "2.44", &err) == 0);
	CHECK_NEAR(v.diameter_m, 2.44 * 0.0254, 1e-15);
	CHECK(store_vehicle_set(&v, "empty_mass_oz", "24.0", &err) == 0);
	CHECK_NEAR(v.empty_mass_kg, 24.0 * 0.028349523125, 1e-15);
	CHECK(store_record_set(STORE_REC_FLIGHT, &f, "site_temperature_f", "50", &conv, &err) == 0);
	CHECK(conv);
	CHECK_NEAR(f.site_temperature_c, 10.0, 1e-12);
	CHECK_INT(store_record_set(STORE_REC_FLIGHT, &f, "site_temperature_f", "212", &conv, &err),
		  AD_ERR_RANGE);	/* 100 C: no launch site */
	CHECK(store_record_set(STORE_REC_FLIGHT, &f, "apogee_m", "3006", &conv, &err) == 0);
	CHECK(!conv);
	CHECK_INT(store_vehicle_set(&v, "cd", "0", &err), AD_ERR_RANGE);
	CHECK_INT(store_vehicle_set(&v, "cd", "abc", &err), AD_ERR_FORMAT);
	CHECK_INT(store_vehicle_set(&v, "colour", "red", &err), AD_ERR_NOTFOUND);
	CHECK(store_vehicle_set(&v, "cd", "", &err) == 0);	/* clears */
	CHECK(isnan(v.cd));
	CHECK(store_record_key(STORE_REC_VEHICLE, 0, NULL) != NULL);
	CHECK(store_record_key(STORE_REC_VEHICLE, 1000, NULL) == NULL);
}

TEST(curve_stats_closed_form)
{
	/* (0,0) implied, then 100 N from 1 s to 2 s, down to 0 at 3 s */
	double t[] = { 1, 2, 3 }, f[] = { 100, 100, 0 };
	struct store_curve c;

	store_curve_stats(t, f, 3, &c);
	CHECK_NEAR(c.total_impulse_ns, 200, 1e-12);
	CHECK_NEAR(c.peak_thrust_n, 100, 0);
	/* 5 % of peak = 5 N: crossed at 0.05 s and at 2.95 s */
	CHECK_NEAR(c.burn_time_s, 2.9, 1e-12);
	/* minus the two corner triangles 0.5 * 0.05 * 5 */
	CHECK_NEAR(c.window_impulse_ns, 200 - 0.25, 1e-12);
	CHECK_NEAR(c.average_thrust_n, 199.75 / 2.9, 1e-12);
	CHECK_STR(c.impulse_class, "H");	/* 160 < 200 <= 320 */
}

TEST(sha256_known_vector)
{
	char path[512], hex[65];
	struct ad_error err = TEST_ERROR;

	snprintf(path, sizeof path, "%s/empty", test_tmpdir());
	test_write_file(path, "");
	CHECK(store_sha256_file(path, hex, &err) == 0);
	CHECK_STR(hex, "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
	CHECK_INT(store_sha256_file("/nonexistent", hex, &err), AD_ERR_IO);
}

/* The store's curve numbers agree with aerodaq thrust's 5 % window. */
TEST(curve_stats_agree_with_thrust_burn_window)
{
	struct store *st = store_with_excerpt("agree.db");
	struct store_motor *list = NULL;
	struct ad_error err = TEST_ERROR;
	size_t n = 0, compared = 0;

	if (!st)
		return;
	CHECK(store_list_motors(st, NULL, &list, &n, &err) == 0);
	for (size_t i = 0; i < n; i++) {
		struct motor_curve c;
		struct store_curve s;
		double *t, *f, ign, bo, win, pk;
		if (list[i].n_curves == 0)
			continue;
		CHECK(store_load_curve(st, list[i].id, 0, &c, &err) == 0);
		/* thrust_burn_window wants the (0,0) point written out */
		t = malloc((c.n + 1) * sizeof *t);
		f = malloc((c.n + 1) * sizeof *f);
		t[0] = f[0] = 0;
		memcpy(t + 1, c.t_s, c.n * sizeof *t);
		memcpy(f + 1, c.f_n, c.n * sizeof *f);
		store_curve_stats(c.t_s, c.f_n, c.n, &s);
		CHECK(thrust_burn_window(t, f, c.n + 1, THRUST_BURN_FRACTION, &ign, &bo, &win, &pk,
					 NULL) == 0);
		CHECK_REL(s.burn_time_s, bo - ign, 1e-12);
		CHECK_REL(s.window_impulse_ns, win, 1e-12);
		CHECK_REL(s.peak_thrust_n, pk, 0);
		CHECK_REL(s.total_impulse_ns, thrust_integrate(t, f, c.n + 1, 0, t[c.n]), 1e-12);
		compared++;
		free(t);
		free(f);
		motor_curve_free(&c);
	}
	CHECK_INT(compared, 7);
	free(list);
	store_close(st);
}
