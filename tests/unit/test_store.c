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
#include "common/log.h"
#include "common/util.h"
#include "tests/test.h"

#include <cjson/cJSON.h>
#include <sqlite3.h>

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
/*
 * A damaged page is found where it matters (docs/schema.md): not by
 * opening (read-only commands pay nothing for the file's size), but by
 * quick_check, which an import runs before writing, and by db check.
 */
TEST(corrupt_database_found_by_import_and_check)
{
	const char *path = db_path("corrupt.db");
	char *tc = fixture("db/thrustcurve-excerpt.json");
	char *ini = fixture("db/seed000.ini");
	struct ad_error err = TEST_ERROR;
	struct store *st = open_ok(path);
	size_t n, n2;
	char *b, *after;
	int fd;

	if (!st)
		return;
	CHECK(store_import(st, tc, NULL, NULL, &err) == 0);
	store_close(st);	/* checkpoints the WAL into the file */
	b = test_read_file(path, &n);
	CHECK_MSG(n >= 8 * 4096, "database only %zu bytes", n);
	/* overwrite the third page (a b-tree page) with garbage */
	fd = open(path, O_WRONLY);
	for (size_t i = 0; i < 4096; i++)
		b[2 * 4096 + i] = (char)(0xA5 ^ (i * 7));
	CHECK(pwrite(fd, b + 2 * 4096, 4096, 2 * 4096) == 4096);
	close(fd);
	st = open_ok(path);
	if (st) {
		CHECK_INT(store_recovered(st), 0);
		CHECK_INT(store_quick_check(st, &err), AD_ERR_FORMAT);
		CHECK_MSG(strstr(err.msg, "corrupt") != NULL, "%s", err.msg);
		CHECK_INT(store_import(st, ini, NULL, NULL, &err), AD_ERR_FORMAT);
		CHECK_MSG(strstr(err.msg, "not imported") && strstr(err.msg, "corrupt"), "%s", err.msg);
		CHECK(store_integrity_check(st, &err) < 0);
		store_close(st);
	}
	after = test_read_file(path, &n2);
	CHECK_MSG(after && n2 == n && memcmp(after, b, n) == 0, "the damaged file was written");
	free(after);
	/* a truncated file: refused at open, or opened and then found by the check */
	path = db_path("truncated.db");
	fd = open(path, O_WRONLY | O_CREAT, 0644);
	CHECK(write(fd, b, 4096 + 100) == 4096 + 100);
	close(fd);
	st = NULL;
	if (store_open(path, &st, &err) == 0) {
		CHECK(store_quick_check(st, &err) < 0);
		store_close(st);
	} else {
		CHECK_MSG(strstr(err.msg, "untouched") != NULL, "%s", err.msg);
	}
	free(b);
	free(ini);
	free(tc);
}

/* A writer that died without closing: found on the next open, and checked. */
TEST(crash_is_detected_and_checked)
{
	const char *path = db_path("crash.db");
	char wal[600];
	struct store_vehicle v;
	struct ad_error err = TEST_ERROR;
	struct store *st = open_ok(path);
	struct stat sb;
	pid_t pid;
	int status;

	if (!st)
		return;
	store_close(st);
	st = open_ok(path);
	CHECK_INT(store_recovered(st), 0);	/* a clean close leaves nothing to recover */
	store_close(st);
	pid = fork();
	if (pid == 0) {
		struct store *s2;
		struct store_vehicle w;
		struct ad_error e2 = AD_ERROR_INIT(NULL);
		store_vehicle_init(&w);
		ad_strlcpy(w.name, "Written before the crash", sizeof w.name);
		if (store_open(path, &s2, &e2) < 0 || store_add_vehicle(s2, &w, NULL, &e2) < 0)
			_exit(10);
		_exit(0);	/* no store_close: the log stays as a crash leaves it */
	}
	CHECK(waitpid(pid, &status, 0) == pid && WIFEXITED(status) && WEXITSTATUS(status) == 0);
	snprintf(wal, sizeof wal, "%s-wal", path);
	CHECK_MSG(stat(wal, &sb) == 0 && sb.st_size > 0, "no write-ahead log left behind");
	st = open_ok(path);
	if (!st)
		return;
	CHECK_INT(store_recovered(st), 1);
	/* the committed write survived the crash */
	CHECK_MSG(store_find_vehicle(st, "Written before the crash", &v, &err) == 0, "%s", err.msg);
	store_close(st);
	st = open_ok(path);
	if (st)
		CHECK_INT(store_recovered(st), 0);
	store_close(st);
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
		int rc = store_import(st, tc, NULL, &r, &err);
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
	CHECK(store_import(st, tc, NULL, &r, &err) == 0);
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
	CHECK(store_import(st, copy, NULL, &r, &err) == 0);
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
		rc = store_import(st, path, NULL, &r, &err);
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
	struct store_import_options cert = { "cert" };
	char out[512], out2[512];
	struct store_import_result r;
	struct store_motor m;
	struct motor_curve a, b;
	struct ad_error err = TEST_ERROR;

	if (!st)
		return;
	CHECK(store_import(st, eng, &cert, &r, &err) == 0);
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
	CHECK_MSG(store_import(st, out2, NULL, &r, &err) == 0, "import rse: %s", err.msg);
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
	CHECK_MSG(store_import(st, ini, NULL, &r, &err) == 0, "%s", err.msg);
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
	CHECK(store_import(st, tc, NULL, &r, &err) == 0);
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
	CHECK(store_import(st, ini, NULL, &r, &err) == 0);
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
	char run[512], opts[1024];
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
	r.peak_raw_n = 43.25;
	ad_strlcpy(r.comp_source, "rig", sizeof r.comp_source);
	r.comp_frequency_hz = 90;
	r.comp_damping_ratio = 0.02;
	r.comp_lowpass_hz = 450;
	r.complete = 1;
	thrust_options_default(&o);
	o.delay_s = 7;
	CHECK(thrust_options_json(&o, opts, sizeof opts, &err) == 0);
	p.options = opts;
	p.run_path = run;
	p.command = "aerodaq thrust run.csv --store --motor 'Test F40'";
	p.rig = "50 kgf stand";
	CHECK_MSG(store_add_static_test(st, "Test F40", &c, &r, &p, &id, &err) == 0, "%s",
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
		/* the options as the thrust module wrote them, stored as they are */
		CHECK_STR(tests[0].options, opts);
		{
			/* JSON an independent parser reads, every option under its name */
			cJSON *j = cJSON_Parse(tests[0].options);
			const cJSON *d = cJSON_GetObjectItemCaseSensitive(j, "delay_s");
			CHECK(cJSON_IsObject(j));
			CHECK(cJSON_IsNumber(d) && d->valuedouble == 7);
			CHECK(cJSON_GetObjectItemCaseSensitive(j, "compensation") != NULL);
			CHECK(cJSON_GetObjectItemCaseSensitive(j, "notch_width_hz") != NULL);
			cJSON_Delete(j);
		}
		CHECK_NEAR(tests[0].peak_raw_n, 43.25, 0);
		CHECK_STR(tests[0].comp_source, "rig");
		CHECK_NEAR(tests[0].comp_frequency_hz, 90, 0);
		CHECK_NEAR(tests[0].comp_damping_ratio, 0.02, 0);
		CHECK_NEAR(tests[0].comp_lowpass_hz, 450, 0);
		CHECK_NEAR(tests[0].complete, 1, 0);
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
	CHECK(store_add_static_test(st, "Test F40", &c, &r, &p, NULL, &err) == 0);
	CHECK(store_find_motor(st, "Test F40", &m, &err) == 0);
	CHECK_INT(m.n_curves, 2);
	CHECK_INT(counts(st).motors, 1);
	/* a missing run file stores nothing */
	p.run_path = "/nonexistent/run.csv";
	CHECK_INT(store_add_static_test(st, "Test F40", &c, &r, &p, NULL, &err), AD_ERR_IO);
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
	CHECK_INT(store_add_static_test(st, "I65", &c, &r, NULL, NULL, &err), AD_ERR_AMBIGUOUS);
	CHECK(strstr(err.msg, "HP-I65W") != NULL);
	{
		struct store_counts c1 = counts(st);
		CHECK(counts_equal(&c0, &c1));
	}
	/* the exact name stores a curve on the certified motor */
	CHECK(store_add_static_test(st, "AeroTech I65W", &c, &r, NULL, NULL, &err) == 0);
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
	CHECK(store_import(st, ini, NULL, &r, &err) == 0);
	/* K550W is linked to the Swift's flight */
	CHECK(store_find_motor(st, "AeroTech K550W", &m, &err) == 0);
	c0 = counts(st);
	CHECK_INT(store_remove(st, STORE_REC_MOTOR, m.id, &err), AD_ERR_ARG);
	CHECK(strstr(err.msg, "1 flight(s)") != NULL);
	c1 = counts(st);
	CHECK(counts_equal(&c0, &c1));
	CHECK(store_find_vehicle(st, "Swift", &v, &err) == 0);
	CHECK_INT(store_remove(st, STORE_REC_VEHICLE, v.id, &err), AD_ERR_ARG);
	CHECK(strstr(err.msg, "1 flight(s)") != NULL);
	/* remove the flight, then both go */
	CHECK(store_list_flights(st, v.id, &fl, &n, &err) == 0);
	CHECK_INT(n, 1);
	if (n == 1)
		CHECK(store_remove(st, STORE_REC_FLIGHT, fl[0].id, &err) == 0);
	free(fl);
	CHECK(store_remove(st, STORE_REC_VEHICLE, v.id, &err) == 0);
	CHECK(store_remove(st, STORE_REC_MOTOR, m.id, &err) == 0);
	c1 = counts(st);
	CHECK_INT(c1.motors, c0.motors - 1);
	CHECK_INT(c1.curves, c0.curves - 1);	/* its curve went with it */
	CHECK_INT(c1.points, c0.points - 26);	/* K550W: 27 samples, the (0,0) one implied */
	CHECK_INT(store_remove(st, STORE_REC_MOTOR, m.id, &err), AD_ERR_NOTFOUND);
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
	CHECK(store_record_set(STORE_REC_VEHICLE, &v, "diameter_in", "2.44", NULL, &err) == 0);
	CHECK_NEAR(v.diameter_m, 2.44 * 0.0254, 1e-15);
	CHECK(store_record_set(STORE_REC_VEHICLE, &v, "empty_mass_oz", "24.0", NULL, &err) == 0);
	CHECK_NEAR(v.empty_mass_kg, 24.0 * 0.028349523125, 1e-15);
	CHECK(store_record_set(STORE_REC_FLIGHT, &f, "site_temperature_f", "50", &conv, &err) == 0);
	CHECK(conv);
	CHECK_NEAR(f.site_temperature_c, 10.0, 1e-12);
	CHECK_INT(store_record_set(STORE_REC_FLIGHT, &f, "site_temperature_f", "212", &conv, &err),
		  AD_ERR_RANGE);	/* 100 C: no launch site */
	CHECK(store_record_set(STORE_REC_FLIGHT, &f, "apogee_m", "3006", &conv, &err) == 0);
	CHECK(!conv);
	CHECK_INT(store_record_set(STORE_REC_VEHICLE, &v, "cd", "0", NULL, &err), AD_ERR_RANGE);
	CHECK_INT(store_record_set(STORE_REC_VEHICLE, &v, "cd", "abc", NULL, &err), AD_ERR_FORMAT);
	CHECK_INT(store_record_set(STORE_REC_VEHICLE, &v, "colour", "red", NULL, &err), AD_ERR_NOTFOUND);
	CHECK(store_record_set(STORE_REC_VEHICLE, &v, "cd", "", NULL, &err) == 0);	/* clears */
	CHECK(isnan(v.cd));
	CHECK(store_record_key(STORE_REC_VEHICLE, 0, NULL) != NULL);
	CHECK(store_record_key(STORE_REC_VEHICLE, 1000, NULL) == NULL);
}

/* The stored curve numbers of a file whose answer is known in closed form. */
TEST(curve_numbers_closed_form)
{
	/* (0,0) implied, then 100 N from 1 s to 2 s, down to 0 at 3 s */
	struct store *st = open_ok(db_path("closed.db"));
	const char *eng = test_tmp_path("closed.eng");
	struct store_curve *c = NULL;
	struct store_motor m;
	struct ad_error err = TEST_ERROR;
	size_t n = 0;

	if (!st)
		return;
	test_write_file(eng, "T100 29 100 P 0.1 0.2 XX\n1 100\n2 100\n3 0\n");
	CHECK_MSG(store_import(st, eng, NULL, NULL, &err) == 0, "%s", err.msg);
	CHECK(store_find_motor(st, "T100", &m, &err) == 0);
	CHECK(store_motor_curves(st, m.id, &c, &n, &err) == 0);
	CHECK_INT(n, 1);
	if (n == 1) {
		CHECK_NEAR(c[0].total_impulse_ns, 200, 1e-12);
		CHECK_NEAR(c[0].peak_thrust_n, 100, 0);
		/* 5 % of peak = 5 N: crossed at 0.05 s and at 2.95 s */
		CHECK_NEAR(c[0].burn_time_s, 2.9, 1e-12);
		/* minus the two corner triangles 0.5 * 0.05 * 5 */
		CHECK_NEAR(c[0].window_impulse_ns, 200 - 0.25, 1e-12);
		CHECK_NEAR(c[0].average_thrust_n, 199.75 / 2.9, 1e-12);
		CHECK_STR(c[0].impulse_class, "H");	/* 160 < 200 <= 320 */
		CHECK_STR(m.impulse_class, "H");
	}
	free(c);
	store_close(st);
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
TEST(curve_numbers_agree_with_thrust_burn_window)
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
		struct store_curve *s = NULL;
		size_t ns = 0;
		double *t, *f, ign, bo, win, pk;
		if (list[i].n_curves == 0)
			continue;
		CHECK(store_load_curve(st, list[i].id, 0, &c, &err) == 0);
		CHECK(store_motor_curves(st, list[i].id, &s, &ns, &err) == 0 && ns == 1);
		/* thrust_burn_window wants the (0,0) point written out */
		t = malloc((c.n + 1) * sizeof *t);
		f = malloc((c.n + 1) * sizeof *f);
		t[0] = f[0] = 0;
		memcpy(t + 1, c.t_s, c.n * sizeof *t);
		memcpy(f + 1, c.f_n, c.n * sizeof *f);
		CHECK(thrust_burn_window(t, f, c.n + 1, THRUST_BURN_FRACTION, &ign, &bo, &win, &pk,
					 NULL) == 0);
		if (ns == 1) {
			CHECK_REL(s[0].burn_time_s, bo - ign, 1e-12);
			CHECK_REL(s[0].window_impulse_ns, win, 1e-12);
			CHECK_REL(s[0].peak_thrust_n, pk, 0);
			CHECK_REL(s[0].total_impulse_ns, thrust_integrate(t, f, c.n + 1, 0, t[c.n]),
				  1e-12);
		}
		compared++;
		free(s);
		free(t);
		free(f);
		motor_curve_free(&c);
	}
	CHECK_INT(compared, 7);
	free(list);
	store_close(st);
}

/* ---- hostile input: names, numbers, curves, records ----------------- */

/* A log sink that keeps the text of every message (to check what a warning names). */
struct capture {
	struct ad_log log;
	char text[8192];
};

static void capture_fn(enum ad_log_level level, const char *msg, void *user)
{
	struct capture *c = user;
	size_t len = strlen(c->text);

	(void)level;
	snprintf(c->text + len, sizeof c->text - len, "%s\n", msg);
}

static void capture_init(struct capture *c)
{
	memset(c, 0, sizeof *c);
	c->log.fn = capture_fn;
	c->log.user = c;
}

/* Names that look like ids are refused on every way in (exit status 2). */
TEST(names_that_look_like_ids_are_refused)
{
	struct store *st = open_ok(db_path("ids.db"));
	struct store_vehicle v, got;
	struct store_motor m;
	struct ad_error err = TEST_ERROR;
	const char *ini = test_tmp_path("ids.ini"), *json = test_tmp_path("ids.json");
	const char *eng = test_tmp_path("ids.eng");
	double t[] = { 0.5, 1.0 }, f[] = { 10, 0 };
	struct motor_curve c;
	struct thrust_result r;
	int64_t id = 0;

	if (!st)
		return;
	store_vehicle_init(&v);
	ad_strlcpy(v.name, "Alpha", sizeof v.name);
	CHECK(store_add_vehicle(st, &v, &id, &err) == 0);
	ad_strlcpy(v.name, "#5", sizeof v.name);
	CHECK_INT(store_add_vehicle(st, &v, NULL, &err), AD_ERR_ARG);
	CHECK_MSG(strstr(err.msg, "may not begin with '#'") != NULL, "%s", err.msg);
	/* leading blanks do not hide it: the field table trims */
	CHECK_INT(store_record_set(STORE_REC_VEHICLE, &v, "name", "  #5", NULL, &err), AD_ERR_ARG);
	/* renaming onto an id */
	CHECK(store_find_vehicle(st, "Alpha", &got, &err) == 0);
	ad_strlcpy(got.name, "#1", sizeof got.name);
	CHECK_INT(store_update_vehicle(st, &got, &err), AD_ERR_ARG);
	/* motors: designation, manufacturer */
	store_motor_init(&m);
	ad_strlcpy(m.manufacturer, "Club", sizeof m.manufacturer);
	ad_strlcpy(m.designation, "#7", sizeof m.designation);
	ad_strlcpy(m.source, "user", sizeof m.source);
	CHECK_INT(store_add_motor(st, &m, NULL, &err), AD_ERR_ARG);
	ad_strlcpy(m.designation, "G40", sizeof m.designation);
	ad_strlcpy(m.manufacturer, "#2", sizeof m.manufacturer);
	CHECK_INT(store_add_motor(st, &m, NULL, &err), AD_ERR_ARG);
	/* a static test of "#9" (no such id) does not create a motor called "#9" */
	motor_curve_init(&c);
	c.n = 2;
	c.t_s = t;
	c.f_n = f;
	memset(&r, 0, sizeof r);
	CHECK(store_add_static_test(st, "#9", &c, &r, NULL, NULL, &err) < 0);
	CHECK_INT(counts(st).motors, 0);
	/* and the importers, with file and line */
	test_write_file(ini, "[vehicle]\nname = #5\n");
	CHECK_INT(store_import(st, ini, NULL, NULL, &err), AD_ERR_FORMAT);
	CHECK_MSG(strstr(err.msg, "ids.ini:2:") && strstr(err.msg, "'#'"), "%s", err.msg);
	test_write_file(json, "[{\"manufacturer\": \"Club\", \"designation\": \"#3\"}]");
	CHECK_INT(store_import(st, json, NULL, NULL, &err), AD_ERR_FORMAT);
	CHECK_MSG(strstr(err.msg, "ids.json:1:") && strstr(err.msg, "'#'"), "%s", err.msg);
	test_write_file(eng, "#4 29 100 P 0.1 0.2 CLUB\n0.5 10\n1.0 0\n");
	CHECK_INT(store_import(st, eng, NULL, NULL, &err), AD_ERR_FORMAT);
	CHECK_MSG(strstr(err.msg, "ids.eng:1:") && strstr(err.msg, "'#'"), "%s", err.msg);
	CHECK_INT(counts(st).vehicles, 1);
	CHECK_INT(counts(st).motors, 0);
	store_close(st);
}

/* A database written before the rule: "#1" names one vehicle and is another's id. */
TEST(a_stored_name_that_looks_like_an_id_is_ambiguous)
{
	const char *path = db_path("legacy-ids.db");
	struct store_vehicle v;
	struct ad_error err = TEST_ERROR;
	struct store *st;

	CHECK(store_create_at_version(path, 3,
				      "INSERT INTO vehicles (id, name, created_utc, updated_utc)"
				      " VALUES (1, 'Alpha', '2020', '2020'), (2, '#1', '2020', '2020');",
				      &err) == 0);
	if (!(st = open_ok(path)))
		return;
	CHECK_INT(store_find_vehicle(st, "#1", &v, &err), AD_ERR_AMBIGUOUS);
	CHECK_MSG(strstr(err.msg, "vehicle #1") && strstr(err.msg, "vehicle #2"), "%s", err.msg);
	CHECK(store_find_vehicle(st, "#2", &v, &err) == 0);
	CHECK_STR(v.name, "#1");
	CHECK(store_find_vehicle(st, "Alpha", &v, &err) == 0);
	CHECK_INT(v.id, 1);
	store_close(st);
}

/* Quotes and backquotes are data, kept as they are; control bytes and bad UTF-8 are refused. */
TEST(hostile_names_are_data_or_refused)
{
	static const char *const kept[] = {
		"Bob's \"Rocket\"", "`touch PWN`", "$(reboot); DROP TABLE vehicles; --",
		"M\xc3\xb6tor \xe2\x80\x94 \xf0\x9f\x9a\x80",
	};
	static const char *const refused[] = {
		"two\nlines", "tab\there", "bell\a", "bad \xff byte", "overlong \xc0\xaf",
		"surrogate \xed\xa0\x80", "cut \xe2\x80",
	};
	struct store *st = open_ok(db_path("hostile.db"));
	struct store_vehicle v, got;
	struct ad_error err = TEST_ERROR;

	if (!st)
		return;
	for (size_t i = 0; i < AD_ARRAY_SIZE(kept); i++) {
		store_vehicle_init(&v);
		ad_strlcpy(v.name, kept[i], sizeof v.name);
		CHECK_MSG(store_add_vehicle(st, &v, NULL, &err) == 0, "'%s': %s", kept[i], err.msg);
		CHECK(store_find_vehicle(st, kept[i], &got, &err) == 0);
		CHECK_STR(got.name, kept[i]);
	}
	for (size_t i = 0; i < AD_ARRAY_SIZE(refused); i++) {
		store_vehicle_init(&v);
		ad_strlcpy(v.name, refused[i], sizeof v.name);
		CHECK_MSG(store_add_vehicle(st, &v, NULL, &err) == AD_ERR_ARG, "'%s' accepted",
			  refused[i]);
	}
	CHECK_INT(counts(st).vehicles, AD_ARRAY_SIZE(kept));
	CHECK(store_integrity_check(st, &err) == 0);
	store_close(st);
}

/* Numbers beyond their field's bounds are refused wherever they come from. */
TEST(absurd_numbers_are_refused)
{
	struct store *st = open_ok(db_path("absurd.db"));
	struct store_vehicle v;
	struct ad_error err = TEST_ERROR;
	const char *ini = test_tmp_path("absurd.ini"), *json = test_tmp_path("absurd.json");

	if (!st)
		return;
	store_vehicle_init(&v);
	CHECK_INT(store_record_set(STORE_REC_VEHICLE, &v, "diameter_m", "1e308", NULL, &err),
		  AD_ERR_RANGE);
	CHECK_INT(store_record_set(STORE_REC_VEHICLE, &v, "diameter_in", "1e307", NULL, &err),
		  AD_ERR_RANGE);	/* 2.54e305 m after conversion */
	CHECK_INT(store_record_set(STORE_REC_VEHICLE, &v, "cd", "nan", NULL, &err) < 0, 1);
	CHECK_INT(store_record_set(STORE_REC_VEHICLE, &v, "cd", "inf", NULL, &err) < 0, 1);
	/* a struct filled by hand is checked too */
	ad_strlcpy(v.name, "Big", sizeof v.name);
	v.length_m = 1e300;
	CHECK_INT(store_add_vehicle(st, &v, NULL, &err), AD_ERR_RANGE);
	CHECK_MSG(strstr(err.msg, "length_m") != NULL, "%s", err.msg);
	test_write_file(ini, "[vehicle]\nname = Big\nempty_mass_kg = 1e308\n");
	CHECK_INT(store_import(st, ini, NULL, NULL, &err), AD_ERR_FORMAT);
	CHECK_MSG(strstr(err.msg, "absurd.ini:3:") != NULL, "%s", err.msg);
	test_write_file(json, "[{\"manufacturer\": \"Club\", \"designation\": \"G1\",\n"
			      "  \"diameter\": 1e300}]");
	CHECK_INT(store_import(st, json, NULL, NULL, &err), AD_ERR_FORMAT);
	CHECK_MSG(strstr(err.msg, "absurd.json:1:") && strstr(err.msg, "diameter"), "%s", err.msg);
	test_write_file(json, "[{\"manufacturer\": \"Club\", \"designation\": \"G1\",\n"
			      "  \"totImpulseNs\": 1e999}]");
	CHECK_INT(store_import(st, json, NULL, NULL, &err), AD_ERR_FORMAT);
	CHECK_INT(counts(st).motors + counts(st).vehicles, 0);
	store_close(st);
}

/*
 * thrustcurve-db curves the .eng reader would refuse are left out, each
 * with a warning naming the motor; the motors are kept. A byte order mark
 * before the JSON is accepted.
 */
TEST(tcdb_curves_the_reader_refuses_are_left_out)
{
	static const char json[] =
		"\xEF\xBB\xBF"	/* a byte order mark */
		"[\n"
		"{\"manufacturer\": \"Club\", \"designation\": \"NEG1\", \"samples\": [[0.1, 5], [0.2, -1], [0.3, 0]]},\n"
		"{\"manufacturer\": \"Club\", \"designation\": \"UNS2\", \"samples\": [[0.2, 5], [0.1, 6], [0.3, 0]]},\n"
		"{\"manufacturer\": \"Club\", \"designation\": \"REP3\", \"samples\": [[0.1, 5], [0.1, 6], [0.3, 0]]},\n"
		"{\"manufacturer\": \"Club\", \"designation\": \"ONE4\", \"samples\": [[0, 0], [0.5, 10]]},\n"
		"{\"manufacturer\": \"Club\", \"designation\": \"ZERO5\", \"samples\": [[0.1, 0], [0.2, 0]]},\n"
		"{\"manufacturer\": \"Club\", \"designation\": \"NEGT6\", \"samples\": [[-0.1, 5], [0.2, 5], [0.3, 0]]},\n"
		"{\"manufacturer\": \"Club\", \"designation\": \"GOOD7\", \"samples\": [[0.1, 5], [0.2, 6], [0.3, 0]]}\n"
		"]\n";
	static const char *const names[] = { "NEG1", "UNS2", "REP3", "ONE4", "ZERO5", "NEGT6" };
	struct store *st = open_ok(db_path("tcdb-rules.db"));
	const char *path = test_tmp_path("rules.json");
	struct capture cap;
	struct ad_error err;
	struct store_import_result r;
	struct store_motor m;

	if (!st)
		return;
	capture_init(&cap);
	err = (struct ad_error)AD_ERROR_INIT(&cap.log);
	test_write_file(path, json);
	CHECK_MSG(store_import(st, path, NULL, &r, &err) == 0, "%s", err.msg);
	CHECK_INT(r.motors_added, 7);
	CHECK_INT(r.curves_added, 1);
	CHECK_INT(r.curves_refused, 6);
	CHECK_INT(cap.log.warnings, 6);
	for (size_t i = 0; i < AD_ARRAY_SIZE(names); i++) {
		char want[64];
		snprintf(want, sizeof want, ":%zu: motor %zu (Club %s): its curve is not imported",
			 i + 2, i + 1, names[i]);
		CHECK_MSG(strstr(cap.text, want) != NULL, "warnings lack '%s':\n%s", want, cap.text);
		CHECK(store_find_motor(st, names[i], &m, &err) == 0 && m.n_curves == 0);
	}
	CHECK(strstr(cap.text, "thrust -1 N < 0") && strstr(cap.text, "must strictly increase") &&
	      strstr(cap.text, "1 point after t = 0") && strstr(cap.text, "no thrust"));
	CHECK(store_find_motor(st, "GOOD7", &m, &err) == 0 && m.n_curves == 1);
	store_close(st);
}

/* A .eng motor whose curve has no thrust, or one point, is refused with its line. */
TEST(eng_import_refuses_curves_without_thrust)
{
	struct store *st = open_ok(db_path("eng-zero.db"));
	const char *path = test_tmp_path("zero.eng");
	struct ad_error err = TEST_ERROR;

	if (!st)
		return;
	test_write_file(path, "; fine\nA1 18 70 3 0.01 0.02 CLUB\n0.1 5\n0.5 0\n"
			      "; no thrust\nZ2 18 70 3 0.01 0.02 CLUB\n0.1 0\n0.5 0\n");
	CHECK_INT(store_import(st, path, NULL, NULL, &err), AD_ERR_FORMAT);
	CHECK_MSG(strstr(err.msg, "zero.eng:6: motor 'Z2'") && strstr(err.msg, "no thrust"), "%s",
		  err.msg);
	test_write_file(path, "P1 18 70 3 0.01 0.02 CLUB\n0.5 10\n");
	CHECK_INT(store_import(st, path, NULL, NULL, &err), AD_ERR_FORMAT);
	CHECK_MSG(strstr(err.msg, "zero.eng:1: motor 'P1'") && strstr(err.msg, "1 point"), "%s",
		  err.msg);
	CHECK_INT(counts(st).motors, 0);
	store_close(st);
}

/* Records files: a key given twice (in any spelling) and a date that is not one, with file:line. */
TEST(records_refuse_duplicate_keys_and_bad_dates)
{
	struct store *st = open_ok(db_path("records.db"));
	const char *path = test_tmp_path("rec.ini");
	struct ad_error err = TEST_ERROR;
	struct store_vehicle v;
	struct store_flight *fl = NULL;
	size_t n = 0;

	if (!st)
		return;
	/* nothing in it: empty, or only comments */
	test_write_file(path, "");
	CHECK_INT(store_import(st, path, NULL, NULL, &err), AD_ERR_FORMAT);
	CHECK_MSG(strstr(err.msg, "rec.ini:1:") != NULL, "%s", err.msg);
	test_write_file(path, "# a comment\n; another\n\n");
	CHECK_INT(store_import(st, path, NULL, NULL, &err), AD_ERR_FORMAT);
	test_write_file(path, "[vehicle]\nname = A\nname = B\n");
	CHECK_INT(store_import(st, path, NULL, NULL, &err), AD_ERR_FORMAT);
	CHECK_MSG(strstr(err.msg, "rec.ini:3:") && strstr(err.msg, "line 2"), "%s", err.msg);
	test_write_file(path, "[vehicle]\nname = A\ndiameter_m = 0.05\n\ndiameter_in = 2\n");
	CHECK_INT(store_import(st, path, NULL, NULL, &err), AD_ERR_FORMAT);
	CHECK_MSG(strstr(err.msg, "rec.ini:5:") && strstr(err.msg, "line 3"), "%s", err.msg);
	test_write_file(path, "[vehicle]\nname = A\n[flight]\nvehicle = A\nmotor = G40\n"
			      "date = not-a-date\n");
	CHECK_INT(store_import(st, path, NULL, NULL, &err), AD_ERR_FORMAT);
	CHECK_MSG(strstr(err.msg, "rec.ini:6:") && strstr(err.msg, "ISO 8601"), "%s", err.msg);
	CHECK_INT(counts(st).vehicles, 0);
	/* the same keys in two sections are fine; a byte order mark before the first line too */
	test_write_file(path, "\xEF\xBB\xBF[vehicle]\nname = A\n[vehicle]\nname = B\n[flight]\n"
			      "vehicle = B\nmotor = G40\ndate = 2000-02-29\n");
	CHECK_MSG(store_import(st, path, NULL, NULL, &err) == 0, "%s", err.msg);
	CHECK(store_find_vehicle(st, "B", &v, &err) == 0);
	CHECK(store_list_flights(st, v.id, &fl, &n, &err) == 0);
	CHECK_INT(n, 1);
	if (n == 1)
		CHECK_STR(fl[0].date, "2000-02-29");
	free(fl);
	store_close(st);
}

/* ISO 8601 dates as precise as known (ISO 8601-1:2019 calendar dates), and what is not one. */
TEST(date_rules)
{
	static const char *const good[] = { "1991", "1991-08", "1991-08-19", "2000-02-29",
					    "1991-08-19T14:30", "1991-08-19T14:30:05Z",
					    "1991-08-19T14:30:05.25+02:00", "1991-08-19 14:30" };
	static const char *const bad[] = { "not-a-date", "91-08-19", "1991-13", "1991-00",
					   "1900-02-29", "1991-04-31", "1991-08-19T24:00",
					   "1991-08-19T14:60", "1991-8-19", "1991-08-19x",
					   "19910819", "" };
	struct store_flight f;
	struct ad_error err = TEST_ERROR;

	for (size_t i = 0; i < AD_ARRAY_SIZE(good); i++) {
		store_flight_init(&f);
		CHECK_MSG(store_record_set(STORE_REC_FLIGHT, &f, "date", good[i], NULL, &err) == 0,
			  "'%s': %s", good[i], err.msg);
	}
	for (size_t i = 0; i + 1 < AD_ARRAY_SIZE(bad); i++) {
		store_flight_init(&f);
		CHECK_MSG(store_record_set(STORE_REC_FLIGHT, &f, "date", bad[i], NULL, &err) ==
				  AD_ERR_FORMAT,
			  "'%s' accepted", bad[i]);
	}
	/* empty: unknown, as for every text */
	CHECK(store_record_set(STORE_REC_FLIGHT, &f, "date", "", NULL, &err) == 0);
}

/* Editing a flight's vehicle by name moves it, or fails naming the vehicle. */
TEST(update_flight_moves_to_the_named_vehicle)
{
	struct store *st = open_ok(db_path("move.db"));
	struct store_vehicle a, b;
	struct store_flight f, got;
	struct ad_error err = TEST_ERROR;

	if (!st)
		return;
	store_vehicle_init(&a);
	ad_strlcpy(a.name, "Alpha", sizeof a.name);
	CHECK(store_add_vehicle(st, &a, &a.id, &err) == 0);
	store_vehicle_init(&b);
	ad_strlcpy(b.name, "Beta", sizeof b.name);
	CHECK(store_add_vehicle(st, &b, &b.id, &err) == 0);
	store_flight_init(&f);
	f.vehicle_id = a.id;
	ad_strlcpy(f.motor_name, "G40", sizeof f.motor_name);
	CHECK(store_add_flight(st, &f, &f.id, &err) == 0);
	CHECK(store_get_flight(st, f.id, &got, &err) == 0);
	CHECK_STR(got.vehicle_name, "Alpha");
	ad_strlcpy(got.vehicle_name, "nosuch", sizeof got.vehicle_name);
	CHECK_INT(store_update_flight(st, &got, &err), AD_ERR_NOTFOUND);
	CHECK_MSG(strstr(err.msg, "'nosuch'") != NULL, "%s", err.msg);
	ad_strlcpy(got.vehicle_name, "beta", sizeof got.vehicle_name);
	CHECK(store_update_flight(st, &got, &err) == 0);
	CHECK(store_get_flight(st, f.id, &got, &err) == 0);
	CHECK_INT(got.vehicle_id, b.id);
	CHECK_STR(got.vehicle_name, "Beta");
	store_close(st);
}

/* A propellant mass above the total mass is refused, as the .eng reader refuses it. */
TEST(motor_prop_mass_above_total_is_refused)
{
	struct store *st = store_with_excerpt("masses.db");
	struct store_motor m;
	struct ad_error err = TEST_ERROR;

	if (!st)
		return;
	CHECK(store_find_motor(st, "AeroTech I65W", &m, &err) == 0);
	CHECK(store_record_set(STORE_REC_MOTOR, &m, "prop_mass_kg", "5", NULL, &err) == 0);
	CHECK_INT(store_update_motor(st, &m, &err), AD_ERR_RANGE);
	CHECK_MSG(strstr(err.msg, "exceeds the total mass") != NULL, "%s", err.msg);
	CHECK(store_find_motor(st, "AeroTech I65W", &m, &err) == 0);
	CHECK_NEAR(m.prop_mass_kg, 0.3697, 1e-12);
	store_close(st);
}

/* ---- export ---------------------------------------------------------- */

/* store_export writes what its reader reads back, and refuses what it would not. */
TEST(export_reads_back_or_refuses)
{
	const char *path = db_path("export.db");
	char *k550 = fixture("motors/AeroTech_K550W.eng");
	const char *out = test_tmp_path("k550.eng"), *keep = test_tmp_path("keep.eng");
	struct motor_curve a, b;
	struct store_motor m;
	struct ad_error err = TEST_ERROR;
	struct store *st = open_ok(path);
	const char *old = db_path("export-old.db");
	char *before;
	int rc;

	if (!st)
		return;
	CHECK(store_import(st, k550, NULL, NULL, &err) == 0);
	CHECK(store_find_motor(st, "AeroTech K550W", &m, &err) == 0);
	CHECK_MSG(store_export(st, m.id, 0, STORE_EXPORT_ENG, out, &err) == 0, "%s", err.msg);
	/* independent answer: the reader on the fixture itself */
	motor_curve_init(&a);
	motor_curve_init(&b);
	CHECK(motor_read_eng(k550, 0, &a, NULL, &err) == 0);
	CHECK(motor_read_eng(out, 0, &b, NULL, &err) == 0);
	CHECK_INT(b.n, a.n);
	for (size_t i = 0; i < a.n && i < b.n; i++) {
		CHECK_NEAR(b.t_s[i], a.t_s[i], 1e-9);
		CHECK_NEAR(b.f_n[i], a.f_n[i], 1e-9);
	}
	motor_curve_free(&a);
	motor_curve_free(&b);
	store_close(st);
	/* stored before the import rules: a repeated time, and a name holding ';' */
	CHECK(store_create_at_version(
		      old, 3,
		      "INSERT INTO motors (id, manufacturer, manufacturer_abbrev, designation,"
		      " diameter_mm, length_mm, delays, prop_mass_kg, total_mass_kg, source,"
		      " created_utc) VALUES (1, 'Club', 'CLUB', 'G40', 29, 124, '7', 0.05, 0.1,"
		      " 'user', '2020'), (2, 'Club', 'CLUB', 'G41;W', 29, 124, '7', 0.05, 0.1,"
		      " 'user', '2020');"
		      "INSERT INTO thrust_curves (id, motor_id, source, format, points_sha256,"
		      " n_points, created_utc) VALUES (1, 1, 'user', 'RASP', 'a', 3, '2020'),"
		      " (2, 2, 'user', 'RASP', 'b', 3, '2020');"
		      "INSERT INTO thrust_points (curve_id, idx, time_s, thrust_n) VALUES"
		      " (1, 0, 0.5, 40), (1, 1, 0.5, 40), (1, 2, 2.5, 0),"
		      " (2, 0, 0.5, 40), (2, 1, 2.0, 40), (2, 2, 2.5, 0);",
		      &err) == 0);
	if (!(st = open_ok(old)))
		goto done;
	test_write_file(keep, "keep\n");
	CHECK(store_export(st, 1, 0, STORE_EXPORT_ENG, keep, &err) < 0);
	CHECK_MSG(strstr(err.msg, "keep.eng") && !strstr(err.msg, "tmp-"), "%s", err.msg);
	/* a curve whose times repeat: the writer refuses what its reader would */
	rc = store_export(st, 2, 0, STORE_EXPORT_ENG, keep, &err);
	CHECK_MSG(rc == AD_ERR_FORMAT || rc == AD_ERR_RANGE || rc == AD_ERR_ARG, "rc %d: %s", rc,
		  err.msg);
	before = test_read_file(keep, NULL);
	CHECK(before && strcmp(before, "keep\n") == 0);
	free(before);
	store_close(st);
done:
	free(k550);
}

/* ---- import: one pass, batches, resuming ---------------------------- */

/*
 * A .eng of several motors read in one pass gives each motor exactly what
 * the reader gives for it by index (the independent answer), comments
 * between and inside the motors included.
 */
TEST(multi_motor_eng_matches_the_reader_by_index)
{
	static const char text[] =
		"; file comment\n"
		"; motor one\n"
		"A1 18 70 3-5 0.0125 0.0250 CLUB\n"
		"0.1 5\n"
		"; a comment inside the data goes to the next motor\n"
		"0.5 2.5 ; a trailing comment\n"
		"0.9 0\n"
		"\n"
		"   ; indented comment for motor two\n"
		"Bee2-13A 24 95 P 0.02 0.04 CLUB\r\n"
		"0.2 1.5\r\n"
		"1.2 0\r\n"
		"C3 29 120 0 0.03 0.06 CLUB\n"
		"0.05 8\n0.3 9\n0.6 0\n";
	struct store *st = open_ok(db_path("multi.db"));
	const char *path = test_tmp_path("multi.eng");
	struct store_import_result r;
	struct ad_error err = TEST_ERROR;
	size_t count = 0;

	if (!st)
		return;
	test_write_file(path, text);
	CHECK_MSG(store_import(st, path, NULL, &r, &err) == 0, "%s", err.msg);
	CHECK_INT(r.motors_added, 3);
	for (size_t i = 0; i < 3; i++) {
		struct motor_curve want, got;
		struct store_motor m;
		char name[96];
		motor_curve_init(&want);
		if (motor_read_eng(path, i, &want, &count, &err) != 0) {
			CHECK_MSG(0, "%s", err.msg);
			break;
		}
		snprintf(name, sizeof name, "CLUB %s", want.name);
		if (store_find_motor(st, name, &m, &err) != 0) {
			CHECK_MSG(0, "%s", err.msg);
			motor_curve_free(&want);
			break;
		}
		CHECK_STR(m.note, want.comment);
		CHECK_STR(m.delays, want.delays);
		CHECK_NEAR(m.prop_mass_kg, want.prop_mass_kg, 0);
		CHECK(store_load_curve(st, m.id, 0, &got, &err) == 0);
		CHECK_INT(got.n, want.n);
		for (size_t k = 0; k < want.n && k < got.n; k++) {
			CHECK_NEAR(got.t_s[k], want.t_s[k], 0);
			CHECK_NEAR(got.f_n[k], want.f_n[k], 0);
		}
		motor_curve_free(&want);
		motor_curve_free(&got);
	}
	CHECK_INT(count, 3);
	store_close(st);
}

/* A thrustcurve-db file of n motors with p samples each (times up to 4 s). */
static void write_tcdb(const char *path, int n, int p)
{
	FILE *f = fopen(path, "w");

	CHECK(f != NULL);
	if (!f)
		return;
	fputs("[\n", f);
	for (int i = 0; i < n; i++) {
		fprintf(f, "{\"manufacturer\": \"Synthetic\", \"designation\": \"S%05d\", \"samples\": [",
			i);
		for (int k = 1; k <= p; k++)
			fprintf(f, "[%.4f, %.3f]%s", k * 4.0 / p, k == p ? 0.0 : 100.0 + k,
				k < p ? ", " : "");
		fprintf(f, "]}%s\n", i + 1 < n ? "," : "");
	}
	fputs("]\n", f);
	fclose(f);
}

/* Runs SQL on a database file directly (what a crash or an old aerodaq leaves). */
static void raw_sql(const char *path, const char *sql)
{
	sqlite3 *db = NULL;
	char *msg = NULL;

	CHECK(sqlite3_open(path, &db) == SQLITE_OK);
	CHECK_MSG(sqlite3_exec(db, sql, NULL, NULL, &msg) == SQLITE_OK, "%s", msg ? msg : "");
	sqlite3_free(msg);
	sqlite3_close(db);
}

/*
 * A file larger than one batch commits in several; one interrupted after
 * some of them (what a kill leaves: whole batches, the file incomplete) is
 * completed by importing it again, to the same counts as one whole import.
 */
TEST(import_commits_in_batches_and_resumes)
{
	const char *path = db_path("batches.db");
	const char *json = test_tmp_path("batches.json");
	/* 3 batches of STORE_IMPORT_BATCH_ROWS rows: each motor is 1 + 40 rows */
	const int motors = 3 * STORE_IMPORT_BATCH_ROWS / 41 - 10, points = 40;
	struct store_import_result r;
	struct store_counts c;
	struct ad_error err = TEST_ERROR;
	struct store *st = open_ok(path);

	if (!st)
		return;
	write_tcdb(json, motors, points);
	CHECK_MSG(store_import(st, json, NULL, &r, &err) == 0, "%s", err.msg);
	CHECK_INT(r.batches, 3);
	CHECK_INT(r.motors_added, motors);
	c = counts(st);
	CHECK_INT(c.points, (size_t)motors * points);
	CHECK_INT(c.imports_incomplete, 0);
	store_close(st);
	/* interrupted: the last third not written, the file not complete */
	raw_sql(path, "DELETE FROM motors WHERE designation >= 'S01000';"
		      "UPDATE import_files SET complete = 0;");
	st = open_ok(path);
	if (!st)
		return;
	CHECK_INT(counts(st).imports_incomplete, 1);
	CHECK_MSG(store_import(st, json, NULL, &r, &err) == 0, "%s", err.msg);
	CHECK(r.resumed);
	CHECK(!r.already_imported);
	CHECK_INT(r.motors_added, motors - 1000);
	CHECK_INT(r.motors_skipped, 1000);
	c = counts(st);
	CHECK_INT(c.motors, motors);
	CHECK_INT(c.points, (size_t)motors * points);
	CHECK_INT(c.import_files, 1);
	CHECK_INT(c.imports_incomplete, 0);
	CHECK(store_import(st, json, NULL, &r, &err) == 0 && r.already_imported);
	store_close(st);
}

/* ---- waiting for another writer ------------------------------------- */

/* A child holds the write lock for hold_s; returns its pid once it has it. */
static pid_t hold_lock(const char *path, double hold_s)
{
	int p[2];
	char c;
	pid_t pid;

	if (pipe(p) != 0)
		return -1;
	pid = fork();
	if (pid == 0) {
		sqlite3 *db;
		close(p[0]);
		if (sqlite3_open(path, &db) != SQLITE_OK ||
		    sqlite3_exec(db, "BEGIN IMMEDIATE", NULL, NULL, NULL) != SQLITE_OK)
			_exit(10);
		if (write(p[1], "x", 1) != 1)
			_exit(11);
		usleep((useconds_t)(hold_s * 1e6));
		sqlite3_exec(db, "COMMIT", NULL, NULL, NULL);
		sqlite3_close(db);
		_exit(0);
	}
	close(p[1]);
	if (read(p[0], &c, 1) != 1)
		pid = -1;
	close(p[0]);
	return pid;
}

/* A writer waits for the lock, says so after a second, and gives up only after the limit. */
TEST(a_writer_waits_and_says_so)
{
	const char *path = db_path("wait.db");
	struct store *st = open_ok(path);
	struct store_vehicle v;
	struct capture cap;
	struct ad_error err;
	double t0;
	pid_t pid;
	int status;

	if (!st)
		return;
	capture_init(&cap);
	err = (struct ad_error)AD_ERROR_INIT(&cap.log);
	store_vehicle_init(&v);
	ad_strlcpy(v.name, "Patient", sizeof v.name);
	pid = hold_lock(path, 1.5);
	CHECK(pid > 0);
	t0 = ad_now_s();
	CHECK_MSG(store_add_vehicle(st, &v, NULL, &err) == 0, "%s", err.msg);
	CHECK_MSG(ad_now_s() - t0 >= 1.0, "did not wait (%.3f s)", ad_now_s() - t0);
	CHECK_INT(cap.log.warnings, 1);
	CHECK_MSG(strstr(cap.text, "waiting for another process") != NULL, "%s", cap.text);
	CHECK(waitpid(pid, &status, 0) == pid);
	store_close(st);
	/* with a short limit it gives up, saying why, and writes nothing */
	setenv("AERODAQ_DB_WAIT_S", "0.3", 1);
	st = open_ok(path);
	unsetenv("AERODAQ_DB_WAIT_S");
	if (!st)
		return;
	pid = hold_lock(path, 1.5);
	ad_strlcpy(v.name, "Impatient", sizeof v.name);
	CHECK_INT(store_add_vehicle(st, &v, NULL, &err), AD_ERR_DB);
	CHECK_MSG(strstr(err.msg, "gave up after") != NULL, "%s", err.msg);
	CHECK(waitpid(pid, &status, 0) == pid);
	CHECK_INT(counts(st).vehicles, 1);
	store_close(st);
	/* a limit that is not a number is refused */
	setenv("AERODAQ_DB_WAIT_S", "soon", 1);
	CHECK_INT(store_open(path, &st, &err), AD_ERR_ARG);
	unsetenv("AERODAQ_DB_WAIT_S");
}

/* ---- what `thrust --store` and `predict --test` need ---------------- */

/* "AeroTek G80T" is close to the stored "AeroTech G80T"; "Z9" is close to nothing. */
TEST(suggest_the_closest_motor)
{
	struct store *st = store_with_excerpt("suggest.db");
	struct ad_error err = TEST_ERROR;
	char buf[160];

	if (!st)
		return;
	CHECK_INT(store_suggest_motor(st, "AeroTek K550W", buf, sizeof buf, &err), 1);
	CHECK_STR(buf, "AeroTech K550W");
	CHECK_INT(store_suggest_motor(st, "AT K55OW", buf, sizeof buf, &err), 1);	/* O for 0 */
	CHECK_STR(buf, "AeroTech K550W");
	CHECK_INT(store_suggest_motor(st, "k1000", buf, sizeof buf, &err), 1);	/* common name */
	CHECK_STR(buf, "Kosdon by AeroTech K1000S");
	CHECK_INT(store_suggest_motor(st, "Z9", buf, sizeof buf, &err), 0);
	CHECK_STR(buf, "");
	CHECK_INT(store_suggest_motor(st, "Estes Industries C6-5", buf, sizeof buf, &err), 0);
	store_close(st);
}

/*
 * A test is found by its curve and by its run file; a measured motor given
 * as "MFR NAME" with the export's manufacturer and name is that motor, and
 * a later test fills the header fields it did not know.
 */
TEST(static_tests_found_by_curve_and_run)
{
	struct store *st = open_ok(db_path("find-test.db"));
	double t[] = { 0.5, 1.0, 2.0, 2.5 }, f[] = { 40, 40, 40, 0 };
	struct store_provenance p = { 0 };
	struct store_static_test got;
	struct motor_curve c;
	struct thrust_result r;
	struct store_motor m;
	struct ad_error err = TEST_ERROR;
	char run[512], sha[65];
	int64_t id = 0;

	if (!st)
		return;
	snprintf(run, sizeof run, "%s/run-f40.csv", test_tmpdir());
	test_write_file(run, "abc");
	motor_curve_init(&c);
	ad_strlcpy(c.name, "F40", sizeof c.name);
	ad_strlcpy(c.manufacturer, "Club", sizeof c.manufacturer);
	c.n = 4;
	c.t_s = t;
	c.f_n = f;
	memset(&r, 0, sizeof r);
	r.total_impulse_ns = 80;
	p.run_path = run;
	CHECK_MSG(store_add_static_test(st, "Club F40", &c, &r, &p, &id, &err) == 0, "%s", err.msg);
	CHECK(store_find_motor(st, "Club F40", &m, &err) == 0);
	CHECK_STR(m.manufacturer, "Club");
	CHECK_STR(m.designation, "F40");
	CHECK(isnan(m.diameter_mm));
	CHECK(store_get_static_test(st, id, &got, &err) == 0);
	CHECK_INT(store_find_static_test(st, got.curve_id, NULL, &got, &err), 1);
	CHECK_INT(got.id, id);
	CHECK(store_sha256_file(run, sha, &err) == 0);
	CHECK_INT(store_find_static_test(st, 0, sha, &got, &err), 1);
	CHECK_INT(got.id, id);
	CHECK_INT(store_find_static_test(st, 0, "0000", &got, &err), 0);
	CHECK_INT(store_get_static_test(st, id + 1, &got, &err), AD_ERR_NOTFOUND);
	/* a second test with the export's header: the unknown fields are filled */
	c.diameter_mm = 29;
	c.length_mm = 124;
	ad_strlcpy(c.delays, "6", sizeof c.delays);
	f[1] = 41;
	CHECK(store_add_static_test(st, "Club F40", &c, &r, &p, NULL, &err) == 0);
	CHECK(store_find_motor(st, "Club F40", &m, &err) == 0);
	CHECK_NEAR(m.diameter_mm, 29, 0);
	CHECK_NEAR(m.length_mm, 124, 0);
	CHECK_STR(m.delays, "6");
	CHECK_INT(m.n_curves, 2);
	CHECK_INT(counts(st).motors, 1);
	store_close(st);
}
