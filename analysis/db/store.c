/*
 * store.c - the SQLite side of the motor and vehicle database (the only
 * file of the suite that includes sqlite3.h). docs/schema.md documents
 * the tables; the migrations below are the schema's only definition.
 *
 * Every connection: foreign keys on, WAL, a busy timeout. Nothing is
 * written to a file before it is known to be an aerodaq database of a
 * version this program understands (or an empty file).
 */
#include "analysis/db/store.h"
#include "analysis/db/store_int.h"

#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include <unistd.h>

#include <nettle/sha2.h>
#include <sqlite3.h>

#include "common/format/motor.h"
#include "analysis/thrust.h"
#include "common/log.h"
#include "common/version.h"
#include "common/util.h"

/* Writers wait this long for each other (two imports at once both succeed). */
#define STORE_BUSY_TIMEOUT_MS 20000

struct store {
	sqlite3 *db;
	char *path;
	int tx_depth;
	int tx_failed;
	char import_source[16];	/* for .eng / .rse motors and curves */
	/* prepared lookups kept for reuse (a lookup by name is several) */
	struct {
		char *sql;
		sqlite3_stmt *stmt;
	} cache[16];
	unsigned cache_next;
};

/* ---- schema and migrations ----------------------------------------- */

/*
 * migrations[v - 1] takes a database from version v - 1 to v. A new
 * database runs them all in order, so the path an old file takes is the
 * path every file took. Never edit a released step: add one.
 */
static const char *const migrations[] = {
	/* 1: motors, curves, vehicles, flights, import files */
	"CREATE TABLE meta (key TEXT PRIMARY KEY, value TEXT NOT NULL) STRICT;"
	"CREATE TABLE import_files ("
	" id INTEGER PRIMARY KEY, path TEXT NOT NULL, sha256 TEXT NOT NULL UNIQUE,"
	" kind TEXT NOT NULL, imported_utc TEXT NOT NULL) STRICT;"
	"CREATE TABLE motors ("
	" id INTEGER PRIMARY KEY,"
	" manufacturer TEXT NOT NULL COLLATE NOCASE,"
	" manufacturer_abbrev TEXT NOT NULL DEFAULT '' COLLATE NOCASE,"
	" designation TEXT NOT NULL COLLATE NOCASE,"
	" common_name TEXT NOT NULL DEFAULT '' COLLATE NOCASE,"
	" impulse_class TEXT NOT NULL DEFAULT '',"
	" diameter_mm REAL, length_mm REAL, delays TEXT NOT NULL DEFAULT '',"
	" prop_mass_kg REAL, total_mass_kg REAL,"
	" type TEXT NOT NULL DEFAULT '' CHECK (type IN ('', 'SU', 'reload', 'hybrid')),"
	" source TEXT NOT NULL CHECK (source IN ('measured', 'cert', 'mfr', 'user')),"
	" cert_org TEXT NOT NULL DEFAULT '', case_info TEXT NOT NULL DEFAULT '',"
	" prop_info TEXT NOT NULL DEFAULT '', tc_motor_id TEXT NOT NULL DEFAULT '',"
	" stated_total_impulse_ns REAL, stated_burn_time_s REAL,"
	" stated_average_thrust_n REAL, stated_peak_thrust_n REAL, stated_isp_s REAL,"
	" note TEXT NOT NULL DEFAULT '',"
	" import_file_id INTEGER REFERENCES import_files(id),"
	" created_utc TEXT NOT NULL,"
	" UNIQUE (manufacturer, designation)) STRICT;"
	"CREATE INDEX motors_designation ON motors(designation);"
	"CREATE INDEX motors_common_name ON motors(common_name);"
	"CREATE TABLE thrust_curves ("
	" id INTEGER PRIMARY KEY,"
	" motor_id INTEGER NOT NULL REFERENCES motors(id) ON DELETE CASCADE,"
	" source TEXT NOT NULL, format TEXT NOT NULL,"
	" file_path TEXT NOT NULL DEFAULT '', file_sha256 TEXT NOT NULL DEFAULT '',"
	" import_file_id INTEGER REFERENCES import_files(id),"
	" points_sha256 TEXT NOT NULL, n_points INTEGER NOT NULL,"
	" total_impulse_ns REAL, window_impulse_ns REAL, burn_time_s REAL,"
	" average_thrust_n REAL, peak_thrust_n REAL, impulse_class TEXT NOT NULL DEFAULT '',"
	" created_utc TEXT NOT NULL,"
	" UNIQUE (motor_id, points_sha256)) STRICT;"
	"CREATE TABLE thrust_points ("
	" curve_id INTEGER NOT NULL REFERENCES thrust_curves(id) ON DELETE CASCADE,"
	" idx INTEGER NOT NULL, time_s REAL NOT NULL, thrust_n REAL NOT NULL,"
	" PRIMARY KEY (curve_id, idx)) STRICT, WITHOUT ROWID;"
	"CREATE TABLE vehicles ("
	" id INTEGER PRIMARY KEY, name TEXT NOT NULL UNIQUE COLLATE NOCASE,"
	" owner TEXT NOT NULL DEFAULT '',"
	" diameter_m REAL, length_m REAL, empty_mass_kg REAL, cg_m REAL, cp_m REAL,"
	" cd REAL, cd_source TEXT NOT NULL DEFAULT '',"
	" note TEXT NOT NULL DEFAULT '',"
	" created_utc TEXT NOT NULL, updated_utc TEXT NOT NULL) STRICT;"
	"CREATE TABLE flights ("
	" id INTEGER PRIMARY KEY,"
	" vehicle_id INTEGER NOT NULL REFERENCES vehicles(id),"
	" motor_id INTEGER REFERENCES motors(id),"
	" motor_name TEXT NOT NULL DEFAULT '',"
	" date TEXT NOT NULL DEFAULT '', site TEXT NOT NULL DEFAULT '',"
	" site_altitude_m REAL, site_temperature_c REAL, delay_s REAL,"
	" liftoff_mass_kg REAL, apogee_m REAL, apogee_error_pct REAL,"
	" apogee_method TEXT NOT NULL DEFAULT '', source TEXT NOT NULL DEFAULT '',"
	" note TEXT NOT NULL DEFAULT '',"
	" import_file_id INTEGER REFERENCES import_files(id),"
	" created_utc TEXT NOT NULL) STRICT;"
	"CREATE INDEX flights_vehicle ON flights(vehicle_id);"
	"CREATE INDEX flights_motor ON flights(motor_id);",

	/* 2: static tests, balance runs; the dynamic-stability and
	 * as-flown columns; .rse mass and CG per thrust point */
	"CREATE TABLE static_tests ("
	" id INTEGER PRIMARY KEY,"
	" motor_id INTEGER NOT NULL REFERENCES motors(id),"
	" curve_id INTEGER NOT NULL REFERENCES thrust_curves(id),"
	" rig TEXT NOT NULL DEFAULT '', run_path TEXT NOT NULL DEFAULT '',"
	" run_sha256 TEXT NOT NULL DEFAULT '', command TEXT NOT NULL DEFAULT '',"
	" options TEXT NOT NULL DEFAULT '',"
	" samples INTEGER, rate_hz REAL, tare_n REAL, drift_n_per_s REAL,"
	" total_impulse_ns REAL, window_impulse_ns REAL, ignition_time_s REAL,"
	" burnout_time_s REAL, burn_time_s REAL, average_thrust_n REAL,"
	" peak_thrust_n REAL, peak_time_s REAL, impulse_class TEXT NOT NULL DEFAULT '',"
	" percent_of_class REAL, designation TEXT NOT NULL DEFAULT '', isp_s REAL,"
	" impulse_uncertainty_ns REAL, stand_frequency_hz REAL, noise_rms_n REAL,"
	" created_utc TEXT NOT NULL) STRICT;"
	"CREATE INDEX static_tests_motor ON static_tests(motor_id);"
	"CREATE INDEX static_tests_curve ON static_tests(curve_id);"
	"CREATE TABLE balance_runs ("
	" id INTEGER PRIMARY KEY,"
	" vehicle_id INTEGER NOT NULL REFERENCES vehicles(id),"
	" rig TEXT NOT NULL DEFAULT '', run_path TEXT NOT NULL DEFAULT '',"
	" run_sha256 TEXT NOT NULL DEFAULT '', command TEXT NOT NULL DEFAULT '',"
	" options TEXT NOT NULL DEFAULT '',"
	" airspeed_mps REAL, rho_kg_m3 REAL, damped_frequency_hz REAL,"
	" natural_frequency_hz REAL, damping_rate_per_s REAL, damping_ratio REAL,"
	" damping_ratio_stderr REAL, c1_nm_per_rad REAL, c2_nms_per_rad REAL,"
	" inertia_kgm2 REAL, k1_m3 REAL, k2_m4 REAL, coulomb_friction_rad REAL,"
	" releases INTEGER, result_json TEXT NOT NULL DEFAULT '',"
	" created_utc TEXT NOT NULL) STRICT;"
	"CREATE INDEX balance_runs_vehicle ON balance_runs(vehicle_id);"
	"ALTER TABLE vehicles ADD COLUMN inertia_kgm2 REAL;"
	"ALTER TABLE vehicles ADD COLUMN k1_m3 REAL;"
	"ALTER TABLE vehicles ADD COLUMN k2_m4 REAL;"
	"ALTER TABLE vehicles ADD COLUMN stability_source TEXT NOT NULL DEFAULT '';"
	"ALTER TABLE vehicles ADD COLUMN nozzle_cg_m REAL;"
	"ALTER TABLE vehicles ADD COLUMN ref_area_m2 REAL;"
	"ALTER TABLE vehicles ADD COLUMN ref_length_m REAL;"
	"ALTER TABLE vehicles ADD COLUMN mount_diameter_m REAL;"
	"ALTER TABLE vehicles ADD COLUMN mount_length_m REAL;"
	"ALTER TABLE vehicles ADD COLUMN guide_length_m REAL;"
	"ALTER TABLE flights ADD COLUMN diameter_m REAL;"
	"ALTER TABLE flights ADD COLUMN length_m REAL;"
	"ALTER TABLE thrust_points ADD COLUMN mass_g REAL;"
	"ALTER TABLE thrust_points ADD COLUMN cg_mm REAL;",

	/* 3: vehicles know the records file they came from, like the rest */
	"ALTER TABLE vehicles ADD COLUMN import_file_id INTEGER REFERENCES import_files(id);",

	/* 4: propellants and the chamber figures of static tests (store_chamber.c) */
	store_chamber_schema_sql,
};

_Static_assert(AD_ARRAY_SIZE(migrations) == STORE_SCHEMA_VERSION,
	       "one migration per schema version");

/* ---- small helpers --------------------------------------------------- */

static int check_source(const char *src, struct ad_error *err);

static int db_fail(struct store *st, struct ad_error *err, const char *what)
{
	return ad_error_set(err, AD_ERR_DB, "%s: %s: %s", st->path, what,
			    sqlite3_errmsg(st->db));
}

static int exec_sql(struct store *st, const char *sql, struct ad_error *err)
{
	char *msg = NULL;

	if (sqlite3_exec(st->db, sql, NULL, NULL, &msg) != SQLITE_OK) {
		ad_error_set(err, AD_ERR_DB, "%s: %s", st->path, msg ? msg : "SQL failed");
		sqlite3_free(msg);
		return AD_ERR_DB;
	}
	return 0;
}

static int prep(struct store *st, const char *sql, sqlite3_stmt **s, struct ad_error *err)
{
	if (sqlite3_prepare_v2(st->db, sql, -1, s, NULL) != SQLITE_OK)
		return db_fail(st, err, "prepare");
	return 0;
}

/*
 * A prepared statement from the connection's cache (lookups run the same
 * few statements thousands of times: preparing costs more than running
 * them). Give it back with unprep(), never sqlite3_finalize().
 */
static int prep_cached(struct store *st, const char *sql, sqlite3_stmt **s,
		       struct ad_error *err)
{
	unsigned i;

	for (i = 0; i < AD_ARRAY_SIZE(st->cache); i++)
		if (st->cache[i].sql && strcmp(st->cache[i].sql, sql) == 0) {
			*s = st->cache[i].stmt;
			return 0;
		}
	if (sqlite3_prepare_v3(st->db, sql, -1, SQLITE_PREPARE_PERSISTENT, s, NULL) != SQLITE_OK)
		return db_fail(st, err, "prepare");
	i = st->cache_next++ % AD_ARRAY_SIZE(st->cache);
	if (st->cache[i].stmt)
		sqlite3_finalize(st->cache[i].stmt);
	free(st->cache[i].sql);
	st->cache[i].sql = ad_strdup(sql);
	st->cache[i].stmt = st->cache[i].sql ? *s : NULL;
	if (!st->cache[i].sql) {
		sqlite3_finalize(*s);
		return ad_error_set(err, AD_ERR_NOMEM, "out of memory");
	}
	return 0;
}

static void unprep(sqlite3_stmt *s)
{
	sqlite3_reset(s);
	sqlite3_clear_bindings(s);
}

static void bind_text(sqlite3_stmt *s, int i, const char *v)
{
	sqlite3_bind_text(s, i, v ? v : "", -1, SQLITE_TRANSIENT);
}

/* Unknown numbers are NULL in the database, NAN in the structs. */
static void bind_real(sqlite3_stmt *s, int i, double v)
{
	if (isfinite(v))
		sqlite3_bind_double(s, i, v);
	else
		sqlite3_bind_null(s, i);
}

static void bind_id(sqlite3_stmt *s, int i, int64_t id)
{
	if (id > 0)
		sqlite3_bind_int64(s, i, id);
	else
		sqlite3_bind_null(s, i);
}

static double col_real(sqlite3_stmt *s, int i)
{
	return sqlite3_column_type(s, i) == SQLITE_NULL ? NAN : sqlite3_column_double(s, i);
}

static void col_text(sqlite3_stmt *s, int i, char *buf, size_t size)
{
	const unsigned char *t = sqlite3_column_text(s, i);
	ad_strlcpy(buf, t ? (const char *)t : "", size);
}

/* Steps a statement that returns no rows; finalizes it. */
static int step_done(struct store *st, sqlite3_stmt *s, struct ad_error *err, const char *what)
{
	int rc = sqlite3_step(s);
	int ret = 0;

	if (rc != SQLITE_DONE)
		ret = db_fail(st, err, what);
	sqlite3_finalize(s);
	return ret;
}

static void now_utc(char *buf, size_t size)
{
	ad_utc_iso8601(buf, size);
}

/* Growing array of records for the list functions. */
static int grow(void **arr, size_t *cap, size_t n, size_t elem)
{
	if (n < *cap)
		return 0;
	size_t nc = *cap ? *cap * 2 : 16;
	void *p = realloc(*arr, nc * elem);
	if (!p)
		return AD_ERR_NOMEM;
	*arr = p;
	*cap = nc;
	return 0;
}

/* ---- transactions ---------------------------------------------------- */

int store_tx_begin(struct store *st, struct ad_error *err)
{
	if (st->tx_depth++ > 0)
		return 0;
	st->tx_failed = 0;
	if (exec_sql(st, "BEGIN IMMEDIATE", err) < 0) {
		st->tx_depth = 0;
		return AD_ERR_DB;
	}
	return 0;
}

int store_tx_end(struct store *st, int rc, struct ad_error *err)
{
	if (rc != 0)
		st->tx_failed = 1;
	if (--st->tx_depth > 0)
		return rc;
	if (st->tx_failed) {
		/* The error that failed the transaction is already in err. */
		sqlite3_exec(st->db, "ROLLBACK", NULL, NULL, NULL);
		return rc ? rc : AD_ERR_DB;
	}
	if (exec_sql(st, "COMMIT", err) < 0) {
		sqlite3_exec(st->db, "ROLLBACK", NULL, NULL, NULL);
		return AD_ERR_DB;
	}
	return 0;
}

/* ---- opening --------------------------------------------------------- */

int store_default_path(char *buf, size_t size, struct ad_error *err)
{
	const char *env = getenv("AERODAQ_DB");
	const char *xdg = getenv("XDG_DATA_HOME");
	const char *home = getenv("HOME");
	int n;

	if (env && *env)
		n = snprintf(buf, size, "%s", env);
	else if (xdg && *xdg == '/')	/* XDG: a relative value is to be ignored */
		n = snprintf(buf, size, "%s/aerodaq/aerodaq.db", xdg);
	else if (home && *home)
		n = snprintf(buf, size, "%s/.local/share/aerodaq/aerodaq.db", home);
	else
		return ad_error_set(err, AD_ERR_ARG,
				    "no database path: give --db PATH or set AERODAQ_DB (HOME is not set)");
	if (n < 0 || (size_t)n >= size)
		return ad_error_set(err, AD_ERR_ARG, "database path too long");
	return 0;
}

/* mkdir -p of the directory part of path. */
static int make_parent_dirs(const char *path, struct ad_error *err)
{
	char dir[PATH_MAX];
	char *slash;

	if (ad_strlcpy(dir, path, sizeof dir) >= sizeof dir)
		return ad_error_set(err, AD_ERR_ARG, "%s: path too long", path);
	slash = strrchr(dir, '/');
	if (!slash || slash == dir)
		return 0;
	*slash = '\0';
	for (char *p = dir + 1; *p; p++) {
		if (*p != '/')
			continue;
		*p = '\0';
		if (mkdir(dir, 0755) != 0 && errno != EEXIST)
			return ad_error_set(err, AD_ERR_IO, "%s: cannot create directory: %s",
					    dir, strerror(errno));
		*p = '/';
	}
	if (mkdir(dir, 0755) != 0 && errno != EEXIST)
		return ad_error_set(err, AD_ERR_IO, "%s: cannot create directory: %s", dir,
				    strerror(errno));
	return 0;
}

static int pragma_int(struct store *st, const char *sql, long long *v, struct ad_error *err)
{
	sqlite3_stmt *s;
	int rc;

	if (sqlite3_prepare_v2(st->db, sql, -1, &s, NULL) != SQLITE_OK)
		return db_fail(st, err, "cannot read the database");
	rc = sqlite3_step(s);
	if (rc == SQLITE_ROW)
		*v = sqlite3_column_int64(s, 0);
	else if (rc != SQLITE_DONE) {
		sqlite3_finalize(s);
		return db_fail(st, err, "cannot read the database");
	} else
		*v = 0;
	sqlite3_finalize(s);
	return 0;
}

/* Applies migrations from the file's version up to target, in one transaction. */
static int migrate(struct store *st, int target, struct ad_error *err)
{
	long long v;
	char sql[256], now[40];
	int rc;

	if ((rc = store_tx_begin(st, err)) < 0)
		return rc;
	/* Re-read under the write lock: another process may have migrated. */
	rc = pragma_int(st, "PRAGMA user_version", &v, err);
	if (rc == 0 && v > target)
		rc = ad_error_set(err, AD_ERR_DB, "%s: schema version %lld is newer than %d",
				  st->path, v, target);
	/* A new file gets its application_id in the same transaction as its
	 * tables: no other process can ever see one without the other. */
	if (rc == 0 && v == 0) {
		snprintf(sql, sizeof sql, "PRAGMA application_id = %d", STORE_APPLICATION_ID);
		rc = exec_sql(st, sql, err);
	}
	for (long long i = v; rc == 0 && i < target; i++)
		rc = exec_sql(st, migrations[i], err);
	if (rc == 0 && v < target) {
		now_utc(now, sizeof now);
		snprintf(sql, sizeof sql,
			 "PRAGMA user_version = %d;"
			 "INSERT INTO meta VALUES ('schema_version', '%d')"
			 " ON CONFLICT(key) DO UPDATE SET value = excluded.value;",
			 target, target);
		rc = exec_sql(st, sql, err);
		if (rc == 0) {
			sqlite3_stmt *s;
			const char *k = v == 0 ? "created_utc" : "migrated_utc";
			rc = prep(st, "INSERT INTO meta VALUES (?1, ?2) ON CONFLICT(key)"
				      " DO UPDATE SET value = excluded.value", &s, err);
			if (rc == 0) {
				bind_text(s, 1, k);
				bind_text(s, 2, now);
				rc = step_done(st, s, err, "meta");
			}
		}
		if (rc == 0 && v == 0)
			rc = exec_sql(st, "INSERT INTO meta VALUES ('created_by', 'aerodaq " AD_VERSION "')",
				      err);
	}
	return store_tx_end(st, rc, err);
}

/* Reads the first bytes of an existing file: is it an SQLite file at all? */
static int check_magic(const char *path, off_t size, struct ad_error *err)
{
	static const char magic[16] = "SQLite format 3";	/* with its NUL */
	char head[16];
	FILE *f;
	size_t got;

	if (size == 0)
		return 0;
	f = fopen(path, "rb");
	if (!f)
		return ad_error_set(err, AD_ERR_IO, "%s: %s", path, strerror(errno));
	got = fread(head, 1, sizeof head, f);
	fclose(f);
	if (got < sizeof head || memcmp(head, magic, sizeof head) != 0)
		return ad_error_set(err, AD_ERR_FORMAT,
				    "%s: not an aerodaq database (not an SQLite file); refused, file left untouched",
				    path);
	return 0;
}

/*
 * Everything that decides whether we may write, by reading only:
 * application_id, tables of a foreign database, schema version, quick
 * check. An empty database passes (migrate() creates it).
 */
static int check_existing(struct store *st, struct ad_error *err)
{
	long long app, ver, tables;
	sqlite3_stmt *s;
	int rc;

	if ((rc = pragma_int(st, "PRAGMA application_id", &app, err)) < 0)
		goto corrupt;
	if ((rc = pragma_int(st, "PRAGMA user_version", &ver, err)) < 0)
		goto corrupt;
	if ((rc = pragma_int(st, "SELECT count(*) FROM sqlite_schema", &tables, err)) < 0)
		goto corrupt;
	if (app == 0 && tables == 0 && ver == 0)
		return 0;	/* new */
	if (app != STORE_APPLICATION_ID)
		return ad_error_set(err, AD_ERR_FORMAT,
				    "%s: not an aerodaq database (an SQLite file of another application, "
				    "application_id 0x%llx, %lld schema objects); refused, file left untouched",
				    st->path, app, tables);
	if (ver > STORE_SCHEMA_VERSION)
		return ad_error_set(err, AD_ERR_FORMAT,
				    "%s: schema version %lld is newer than this aerodaq understands (%d); "
				    "use a newer aerodaq. Refused, file left untouched",
				    st->path, ver, STORE_SCHEMA_VERSION);
	if (ver < 1)
		return ad_error_set(err, AD_ERR_FORMAT,
				    "%s: aerodaq database without a schema version; refused, file left untouched",
				    st->path);
	/* A damaged file must be refused before we write into it. */
	if (sqlite3_prepare_v2(st->db, "PRAGMA quick_check(1)", -1, &s, NULL) != SQLITE_OK)
		goto corrupt_db;
	rc = sqlite3_step(s);
	if (rc != SQLITE_ROW || strcmp((const char *)sqlite3_column_text(s, 0), "ok") != 0) {
		ad_error_set(err, AD_ERR_FORMAT,
			     "%s: corrupt aerodaq database (quick_check: %s); refused, file left untouched",
			     st->path,
			     rc == SQLITE_ROW ? (const char *)sqlite3_column_text(s, 0)
					      : sqlite3_errmsg(st->db));
		sqlite3_finalize(s);
		return AD_ERR_FORMAT;
	}
	sqlite3_finalize(s);
	return 0;
corrupt_db:
corrupt:
	return ad_error_set(err, AD_ERR_FORMAT,
			    "%s: not an aerodaq database or corrupt (%s); refused, file left untouched",
			    st->path, sqlite3_errmsg(st->db));
}

/* Opens the connection and sets the per-connection pragmas (no writes). */
static int open_conn(const char *path, struct store **out, struct ad_error *err)
{
	struct store *st = calloc(1, sizeof *st);

	if (!st || !(st->path = ad_strdup(path))) {
		free(st);
		return ad_error_set(err, AD_ERR_NOMEM, "out of memory");
	}
	if (sqlite3_open_v2(path, &st->db, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, NULL) !=
	    SQLITE_OK) {
		ad_error_set(err, AD_ERR_DB, "%s: cannot open: %s", path,
			     st->db ? sqlite3_errmsg(st->db) : "out of memory");
		store_close(st);
		return AD_ERR_DB;
	}
	sqlite3_extended_result_codes(st->db, 1);
	sqlite3_busy_timeout(st->db, STORE_BUSY_TIMEOUT_MS);
	if (exec_sql(st, "PRAGMA foreign_keys = ON", err) < 0) {
		store_close(st);
		return AD_ERR_DB;
	}
	*out = st;
	return 0;
}

/*
 * Switching to WAL needs an exclusive lock. When two processes open a new
 * file at once, SQLite may answer SQLITE_BUSY at once instead of waiting
 * in the busy handler (it refuses a lock upgrade that could deadlock), so
 * the switch is retried here for as long as the busy timeout.
 */
static int set_wal(struct store *st, struct ad_error *err)
{
	sqlite3_stmt *s;
	int rc = prep(st, "PRAGMA journal_mode = WAL", &s, err), step;
	double deadline = ad_now_s() + STORE_BUSY_TIMEOUT_MS / 1000.0;

	if (rc < 0)
		return rc;
	while ((step = sqlite3_step(s)) != SQLITE_ROW && (step & 0xff) == SQLITE_BUSY &&
	       ad_now_s() < deadline) {
		sqlite3_reset(s);
		usleep(5000);
	}
	if (step != SQLITE_ROW) {
		rc = db_fail(st, err, "cannot switch to WAL");
	} else if (strcasecmp((const char *)sqlite3_column_text(s, 0), "wal") != 0) {
		/* e.g. a network filesystem without shared memory: say so, go on. */
		ad_warn(err, "%s: journal mode is %s, not WAL", st->path,
			(const char *)sqlite3_column_text(s, 0));
	}
	sqlite3_finalize(s);
	return rc;
}

int store_open(const char *path, struct store **out, struct ad_error *err)
{
	char defpath[PATH_MAX];
	struct stat sb;
	struct store *st = NULL;
	int rc;

	*out = NULL;
	if (!path || !*path) {
		if ((rc = store_default_path(defpath, sizeof defpath, err)) < 0)
			return rc;
		path = defpath;
	}
	if (stat(path, &sb) == 0) {
		if (!S_ISREG(sb.st_mode))
			return ad_error_set(err, AD_ERR_FORMAT, "%s: not a regular file", path);
		if ((rc = check_magic(path, sb.st_size, err)) < 0)
			return rc;
	} else if (errno == ENOENT) {
		if ((rc = make_parent_dirs(path, err)) < 0)
			return rc;
	} else {
		return ad_error_set(err, AD_ERR_IO, "%s: %s", path, strerror(errno));
	}
	if ((rc = open_conn(path, &st, err)) < 0)
		return rc;
	if ((rc = check_existing(st, err)) < 0)
		goto fail;
	/* From here on we know the file is ours (or new): writing is allowed. */
	if ((rc = set_wal(st, err)) < 0)
		goto fail;
	if ((rc = migrate(st, STORE_SCHEMA_VERSION, err)) < 0)
		goto fail;
	*out = st;
	return 0;
fail:
	store_close(st);
	return rc;
}

void store_close(struct store *st)
{
	if (!st)
		return;
	for (size_t i = 0; i < AD_ARRAY_SIZE(st->cache); i++) {
		if (st->cache[i].stmt)
			sqlite3_finalize(st->cache[i].stmt);
		free(st->cache[i].sql);
	}
	if (st->db)
		sqlite3_close(st->db);
	free(st->path);
	free(st);
}

sqlite3 *store_sqlite(struct store *st)
{
	return st->db;
}

const char *store_path(const struct store *st)
{
	return st->path;
}

int store_schema_version(struct store *st)
{
	long long v = -1;

	if (pragma_int(st, "PRAGMA user_version", &v, NULL) < 0)
		return -1;
	return (int)v;
}

int store_set_import_source(struct store *st, const char *source, struct ad_error *err)
{
	int rc;

	if (!source)
		source = "user";
	if ((rc = check_source(source, err)) < 0)
		return rc;
	ad_strlcpy(st->import_source, source, sizeof st->import_source);
	return 0;
}

const char *store_import_source(const struct store *st)
{
	return st->import_source[0] ? st->import_source : "user";
}

int store_create_at_version(const char *path, int version, const char *sql,
			    struct ad_error *err)
{
	struct store *st;
	int rc;

	if (version < 1 || version > STORE_SCHEMA_VERSION)
		return ad_error_set(err, AD_ERR_ARG, "no schema version %d", version);
	if ((rc = open_conn(path, &st, err)) < 0)
		return rc;
	rc = set_wal(st, err);
	if (rc == 0)
		rc = migrate(st, version, err);
	if (rc == 0 && sql)
		rc = exec_sql(st, sql, err);
	store_close(st);
	return rc;
}

/* ---- SHA-256 --------------------------------------------------------- */

static void hex_digest(const uint8_t *d, char hex[65])
{
	for (int i = 0; i < SHA256_DIGEST_SIZE; i++)
		snprintf(hex + 2 * i, 3, "%02x", d[i]);
}

int store_sha256_file(const char *path, char hex[65], struct ad_error *err)
{
	struct sha256_ctx ctx;
	uint8_t buf[65536], d[SHA256_DIGEST_SIZE];
	size_t got;
	FILE *f = fopen(path, "rb");

	if (!f)
		return ad_error_set(err, AD_ERR_IO, "%s: %s", path, strerror(errno));
	sha256_init(&ctx);
	while ((got = fread(buf, 1, sizeof buf, f)) > 0)
		sha256_update(&ctx, got, buf);
	if (ferror(f)) {
		fclose(f);
		return ad_error_set(err, AD_ERR_IO, "%s: read error", path);
	}
	fclose(f);
	sha256_digest(&ctx, sizeof d, d);
	hex_digest(d, hex);
	return 0;
}

/* Identity of a curve: SHA-256 of its points as "%.9g %.9g\n" lines. */
static void points_sha256(const struct motor_curve *c, char hex[65])
{
	struct sha256_ctx ctx;
	uint8_t d[SHA256_DIGEST_SIZE];
	char line[80];

	sha256_init(&ctx);
	for (size_t i = 0; i < c->n; i++) {
		int n = snprintf(line, sizeof line, "%.9g %.9g\n", c->t_s[i], c->f_n[i]);
		sha256_update(&ctx, (size_t)n, (const uint8_t *)line);
	}
	sha256_digest(&ctx, sizeof d, d);
	hex_digest(d, hex);
}

/* ---- motors ---------------------------------------------------------- */

#define MOTOR_COLS                                                                 \
	"m.id, m.manufacturer, m.manufacturer_abbrev, m.designation, m.common_name, "  \
	"m.impulse_class, m.diameter_mm, m.length_mm, m.delays, m.prop_mass_kg, "     \
	"m.total_mass_kg, m.type, m.source, m.cert_org, m.case_info, m.prop_info, "    \
	"m.tc_motor_id, m.stated_total_impulse_ns, m.stated_burn_time_s, "            \
	"m.stated_average_thrust_n, m.stated_peak_thrust_n, m.stated_isp_s, m.note, " \
	"m.created_utc, (SELECT count(*) FROM thrust_curves c WHERE c.motor_id = m.id), "  \
	"fc.id, fc.total_impulse_ns, fc.burn_time_s, fc.average_thrust_n, "             \
	"fc.peak_thrust_n, fc.impulse_class"
/* The first curve of each motor, joined for the computed values. */
#define MOTOR_FROM                                                                 \
	" FROM motors m LEFT JOIN thrust_curves fc ON fc.id ="                        \
	" (SELECT min(c2.id) FROM thrust_curves c2 WHERE c2.motor_id = m.id)"

void store_motor_init(struct store_motor *m)
{
	memset(m, 0, sizeof *m);
	m->diameter_mm = m->length_mm = m->prop_mass_kg = m->total_mass_kg = NAN;
	m->total_impulse_ns = m->burn_time_s = m->average_thrust_n = NAN;
	m->peak_thrust_n = m->isp_s = NAN;
	m->curve_total_impulse_ns = m->curve_burn_time_s = NAN;
	m->curve_average_thrust_n = m->curve_peak_thrust_n = NAN;
}

static void read_motor(sqlite3_stmt *s, struct store_motor *m)
{
	store_motor_init(m);
	m->id = sqlite3_column_int64(s, 0);
	col_text(s, 1, m->manufacturer, sizeof m->manufacturer);
	col_text(s, 2, m->manufacturer_abbrev, sizeof m->manufacturer_abbrev);
	col_text(s, 3, m->designation, sizeof m->designation);
	col_text(s, 4, m->common_name, sizeof m->common_name);
	col_text(s, 5, m->impulse_class, sizeof m->impulse_class);
	m->diameter_mm = col_real(s, 6);
	m->length_mm = col_real(s, 7);
	col_text(s, 8, m->delays, sizeof m->delays);
	m->prop_mass_kg = col_real(s, 9);
	m->total_mass_kg = col_real(s, 10);
	col_text(s, 11, m->type, sizeof m->type);
	col_text(s, 12, m->source, sizeof m->source);
	col_text(s, 13, m->cert_org, sizeof m->cert_org);
	col_text(s, 14, m->case_info, sizeof m->case_info);
	col_text(s, 15, m->prop_info, sizeof m->prop_info);
	col_text(s, 16, m->tc_motor_id, sizeof m->tc_motor_id);
	m->total_impulse_ns = col_real(s, 17);
	m->burn_time_s = col_real(s, 18);
	m->average_thrust_n = col_real(s, 19);
	m->peak_thrust_n = col_real(s, 20);
	m->isp_s = col_real(s, 21);
	col_text(s, 22, m->note, sizeof m->note);
	col_text(s, 23, m->created_utc, sizeof m->created_utc);
	m->n_curves = (size_t)sqlite3_column_int64(s, 24);
	m->curve_id = sqlite3_column_int64(s, 25);
	m->curve_total_impulse_ns = col_real(s, 26);
	m->curve_burn_time_s = col_real(s, 27);
	m->curve_average_thrust_n = col_real(s, 28);
	m->curve_peak_thrust_n = col_real(s, 29);
	col_text(s, 30, m->curve_impulse_class, sizeof m->curve_impulse_class);
}

int store_get_motor(struct store *st, int64_t id, struct store_motor *out,
		    struct ad_error *err)
{
	sqlite3_stmt *s;
	int rc = prep_cached(st, "SELECT " MOTOR_COLS MOTOR_FROM " WHERE m.id = ?1", &s, err);

	if (rc < 0)
		return rc;
	sqlite3_bind_int64(s, 1, id);
	rc = sqlite3_step(s);
	if (rc == SQLITE_ROW) {
		read_motor(s, out);
		rc = 0;
	} else if (rc == SQLITE_DONE) {
		rc = ad_error_set(err, AD_ERR_NOTFOUND, "no motor #%lld", (long long)id);
	} else {
		rc = db_fail(st, err, "motor");
	}
	unprep(s);
	return rc;
}

/*
 * Runs one lookup rule: sql selects MOTOR_COLS with up to two text
 * parameters. Appends matches (at most cap) to found; returns the count.
 */
static int motor_rule(struct store *st, const char *where, const char *a, const char *b,
		      struct store_motor *found, int nfound, int cap, struct ad_error *err)
{
	char sql[2048];
	sqlite3_stmt *s;
	int rc;

	snprintf(sql, sizeof sql, "SELECT " MOTOR_COLS MOTOR_FROM " WHERE %s ORDER BY m.id",
		 where);
	if ((rc = prep_cached(st, sql, &s, err)) < 0)
		return rc;
	bind_text(s, 1, a);
	if (b)
		bind_text(s, 2, b);
	while ((rc = sqlite3_step(s)) == SQLITE_ROW) {
		int64_t id = sqlite3_column_int64(s, 0);
		int dup = 0;
		for (int i = 0; i < nfound; i++)
			dup |= found[i].id == id;
		if (!dup && nfound < cap)
			read_motor(s, &found[nfound++]);
		else if (!dup)
			nfound++;	/* counted, not kept */
	}
	if (rc != SQLITE_DONE) {
		rc = db_fail(st, err, "motor lookup");
		unprep(s);
		return rc;
	}
	unprep(s);
	return nfound;
}

#define MAX_CANDIDATES 32

/*
 * "MANUFACTURER NAME" rules: every split of the name at a blank is
 * tried (manufacturers have blanks: "Cesaroni Technology"), with the
 * .eng abbreviations ("AT") mapped to the full name.
 */
static int motor_rule_split(struct store *st, const char *name, const char *col,
			    struct store_motor *found, int nfound, struct ad_error *err)
{
	char where[512], mfr[128];

	snprintf(where, sizeof where,
		 "m.%s = ?2 AND (m.manufacturer = ?1 OR m.manufacturer_abbrev = ?1"
		 " OR replace(m.manufacturer, ' ', '') = replace(?1, ' ', ''))",
		 col);
	for (const char *sp = strchr(name, ' '); sp; sp = strchr(sp + 1, ' ')) {
		size_t len = (size_t)(sp - name);
		const char *alias;
		if (len >= sizeof mfr)
			break;
		memcpy(mfr, name, len);
		mfr[len] = '\0';
		ad_strtrim(mfr);
		alias = store_manufacturer_alias(mfr);
		nfound = motor_rule(st, where, alias ? alias : mfr, sp + 1, found, nfound,
				    MAX_CANDIDATES, err);
		if (nfound < 0)
			return nfound;
	}
	return nfound;
}

static int ambiguous(const char *name, const struct store_motor *c, int n,
		     struct ad_error *err)
{
	char list[900] = "";
	size_t len = 0;

	for (int i = 0; i < n && i < MAX_CANDIDATES && len < sizeof list - 1; i++) {
		int w = snprintf(list + len, sizeof list - len, "%s%s %s (#%lld, %s)",
				 i ? ", " : "", c[i].manufacturer, c[i].designation,
				 (long long)c[i].id, c[i].source);
		if (w < 0)
			break;
		len += (size_t)w;
	}
	if (len >= sizeof list)
		len = sizeof list - 1;
	return ad_error_set(err, AD_ERR_AMBIGUOUS,
			    "motor '%s' is ambiguous: %d motors match: %s%s; give the manufacturer "
			    "and designation or #ID",
			    name, n, list, n > MAX_CANDIDATES ? ", ..." : "");
}

int store_find_motor(struct store *st, const char *name, struct store_motor *out,
		     struct ad_error *err)
{
	struct store_motor *found;
	char trimmed[160], stripped[160];
	int n = 0, rc;

	if (!name || ad_strlcpy(trimmed, name, sizeof trimmed) >= sizeof trimmed)
		return ad_error_set(err, AD_ERR_ARG, "motor name missing or too long");
	ad_strtrim(trimmed);
	if (!*trimmed)
		return ad_error_set(err, AD_ERR_ARG, "empty motor name");
	if (trimmed[0] == '#') {
		long id;
		if (ad_parse_long(trimmed + 1, &id) < 0 || id <= 0)
			return ad_error_set(err, AD_ERR_ARG, "motor '%s': expected #ID", trimmed);
		return store_get_motor(st, id, out, err);
	}
	found = calloc(MAX_CANDIDATES, sizeof *found);
	if (!found)
		return ad_error_set(err, AD_ERR_NOMEM, "out of memory");
	/* Rules in order of specificity; the first rule with matches decides. */
	ad_strlcpy(stripped, trimmed, sizeof stripped);
	for (int pass = 0; pass < 2 && n == 0; pass++) {
		const char *q = pass == 0 ? trimmed : stripped;
		if (pass == 1) {
			/* "I65-15", "USR L1000-25": a designation with its delay */
			char *dash = strrchr(stripped, '-');
			if (!dash || dash == stripped || !dash[1] ||
			    strspn(dash + 1, "0123456789P") != strlen(dash + 1))
				break;
			*dash = '\0';
		}
		n = motor_rule_split(st, q, "designation", found, 0, err);
		if (n == 0)
			n = motor_rule(st, "m.designation = ?1", q, NULL, found, 0, MAX_CANDIDATES,
				       err);
		if (n == 0)
			n = motor_rule(st, "m.common_name = ?1", q, NULL, found, 0, MAX_CANDIDATES,
				       err);
		if (n == 0)
			n = motor_rule_split(st, q, "common_name", found, 0, err);
	}
	if (n < 0) {
		rc = n;
	} else if (n == 0) {
		rc = ad_error_set(err, AD_ERR_NOTFOUND,
				  "no motor '%s' in %s (try: aerodaq db list motors)", trimmed,
				  st->path);
	} else if (n > 1) {
		rc = ambiguous(trimmed, found, n, err);
	} else {
		*out = found[0];
		rc = 0;
	}
	free(found);
	return rc;
}

int store_list_motors(struct store *st, const struct store_motor_filter *f,
		      struct store_motor **out, size_t *n, struct ad_error *err)
{
	/* Class order: "1/8A" < "1/4A" < "1/2A" < "A" < "B" ... < "O" < "P" ...; unknown last. */
	static const char sql[] =
		"SELECT " MOTOR_COLS MOTOR_FROM
		" WHERE (?1 IS NULL OR m.impulse_class = ?1 COLLATE NOCASE)"
		" AND (?2 IS NULL OR m.manufacturer = ?2 OR m.manufacturer_abbrev = ?2)"
		" AND (?3 IS NULL OR m.source = ?3)"
		" AND (?4 IS NULL OR m.diameter_mm = ?4)"
		" ORDER BY CASE m.impulse_class WHEN '1/8A' THEN -3 WHEN '1/4A' THEN -2"
		" WHEN '1/2A' THEN -1 WHEN '' THEN 1000 ELSE unicode(m.impulse_class) - 65 END,"
		" m.manufacturer, m.designation, m.id";
	struct store_motor *arr = NULL;
	size_t cap = 0, cnt = 0;
	sqlite3_stmt *s;
	int rc;

	*out = NULL;
	*n = 0;
	if ((rc = prep(st, sql, &s, err)) < 0)
		return rc;
	if (f && f->impulse_class)
		bind_text(s, 1, f->impulse_class);
	if (f && f->manufacturer) {
		const char *alias = store_manufacturer_alias(f->manufacturer);
		bind_text(s, 2, alias ? alias : f->manufacturer);
	}
	if (f && f->source)
		bind_text(s, 3, f->source);
	if (f && f->diameter_mm > 0)
		sqlite3_bind_double(s, 4, f->diameter_mm);
	while ((rc = sqlite3_step(s)) == SQLITE_ROW) {
		if (grow((void **)&arr, &cap, cnt, sizeof *arr) < 0) {
			sqlite3_finalize(s);
			free(arr);
			return ad_error_set(err, AD_ERR_NOMEM, "out of memory");
		}
		read_motor(s, &arr[cnt++]);
	}
	if (rc != SQLITE_DONE) {
		rc = db_fail(st, err, "list motors");
		sqlite3_finalize(s);
		free(arr);
		return rc;
	}
	sqlite3_finalize(s);
	*out = arr;
	*n = cnt;
	return 0;
}

static const char *const source_names[] = { "measured", "cert", "mfr", "user" };

static int check_source(const char *src, struct ad_error *err)
{
	for (size_t i = 0; i < AD_ARRAY_SIZE(source_names); i++)
		if (strcmp(src, source_names[i]) == 0)
			return 0;
	return ad_error_set(err, AD_ERR_ARG,
			    "motor source '%s': expected measured, cert, mfr or user", src);
}

static int bind_motor(sqlite3_stmt *s, const struct store_motor *m)
{
	bind_text(s, 1, m->manufacturer);
	bind_text(s, 2, m->manufacturer_abbrev);
	bind_text(s, 3, m->designation);
	bind_text(s, 4, m->common_name);
	bind_text(s, 5, m->impulse_class);
	bind_real(s, 6, m->diameter_mm);
	bind_real(s, 7, m->length_mm);
	bind_text(s, 8, m->delays);
	bind_real(s, 9, m->prop_mass_kg);
	bind_real(s, 10, m->total_mass_kg);
	bind_text(s, 11, m->type);
	bind_text(s, 12, m->source);
	bind_text(s, 13, m->cert_org);
	bind_text(s, 14, m->case_info);
	bind_text(s, 15, m->prop_info);
	bind_text(s, 16, m->tc_motor_id);
	bind_real(s, 17, m->total_impulse_ns);
	bind_real(s, 18, m->burn_time_s);
	bind_real(s, 19, m->average_thrust_n);
	bind_real(s, 20, m->peak_thrust_n);
	bind_real(s, 21, m->isp_s);
	bind_text(s, 22, m->note);
	return 23;
}

static int validate_motor(const struct store_motor *m, struct ad_error *err)
{
	int rc;

	if (!m->manufacturer[0] || !m->designation[0])
		return ad_error_set(err, AD_ERR_ARG, "a motor needs a manufacturer and a designation");
	if ((rc = check_source(m->source, err)) < 0)
		return rc;
	if (m->type[0] && strcmp(m->type, "SU") && strcmp(m->type, "reload") &&
	    strcmp(m->type, "hybrid"))
		return ad_error_set(err, AD_ERR_ARG,
				    "motor %s %s: type '%s': expected SU, reload or hybrid",
				    m->manufacturer, m->designation, m->type);
	return 0;
}

static int insert_motor(struct store *st, const struct store_motor *m, int64_t file_id,
			int64_t *id, struct ad_error *err)
{
	static const char sql[] =
		"INSERT INTO motors (manufacturer, manufacturer_abbrev, designation, common_name,"
		" impulse_class, diameter_mm, length_mm, delays, prop_mass_kg, total_mass_kg,"
		" type, source, cert_org, case_info, prop_info, tc_motor_id,"
		" stated_total_impulse_ns, stated_burn_time_s, stated_average_thrust_n,"
		" stated_peak_thrust_n, stated_isp_s, note, import_file_id, created_utc)"
		" VALUES (?1,?2,?3,?4,?5,?6,?7,?8,?9,?10,?11,?12,?13,?14,?15,?16,?17,?18,?19,"
		"?20,?21,?22,?23,?24)";
	char now[40];
	sqlite3_stmt *s;
	int rc, i;

	if ((rc = validate_motor(m, err)) < 0)
		return rc;
	if ((rc = prep(st, sql, &s, err)) < 0)
		return rc;
	i = bind_motor(s, m);
	bind_id(s, i++, file_id);
	now_utc(now, sizeof now);
	bind_text(s, i, now);
	rc = sqlite3_step(s);
	if (rc == SQLITE_CONSTRAINT_UNIQUE) {
		rc = ad_error_set(err, AD_ERR_ARG, "motor %s %s already exists",
				  m->manufacturer, m->designation);
	} else if (rc != SQLITE_DONE) {
		rc = db_fail(st, err, "add motor");
	} else {
		rc = 0;
		if (id)
			*id = sqlite3_last_insert_rowid(st->db);
	}
	sqlite3_finalize(s);
	return rc;
}

int store_add_motor(struct store *st, const struct store_motor *m, int64_t *id,
		    struct ad_error *err)
{
	int rc = store_tx_begin(st, err);

	if (rc < 0)
		return rc;
	rc = insert_motor(st, m, 0, id, err);
	return store_tx_end(st, rc, err);
}

int store_update_motor(struct store *st, const struct store_motor *m,
		       struct ad_error *err)
{
	static const char sql[] =
		"UPDATE motors SET manufacturer = ?1, manufacturer_abbrev = ?2, designation = ?3,"
		" common_name = ?4, impulse_class = ?5, diameter_mm = ?6, length_mm = ?7,"
		" delays = ?8, prop_mass_kg = ?9, total_mass_kg = ?10, type = ?11, source = ?12,"
		" cert_org = ?13, case_info = ?14, prop_info = ?15, tc_motor_id = ?16,"
		" stated_total_impulse_ns = ?17, stated_burn_time_s = ?18,"
		" stated_average_thrust_n = ?19, stated_peak_thrust_n = ?20, stated_isp_s = ?21,"
		" note = ?22 WHERE id = ?23";
	sqlite3_stmt *s;
	int rc, i;

	if ((rc = validate_motor(m, err)) < 0)
		return rc;
	if ((rc = store_tx_begin(st, err)) < 0)
		return rc;
	if ((rc = prep(st, sql, &s, err)) == 0) {
		i = bind_motor(s, m);
		sqlite3_bind_int64(s, i, m->id);
		rc = sqlite3_step(s);
		if (rc == SQLITE_CONSTRAINT_UNIQUE)
			rc = ad_error_set(err, AD_ERR_ARG, "motor %s %s already exists", m->manufacturer,
					  m->designation);
		else if (rc != SQLITE_DONE)
			rc = db_fail(st, err, "update motor");
		else
			rc = sqlite3_changes(st->db) == 1
				     ? 0
				     : ad_error_set(err, AD_ERR_NOTFOUND, "no motor #%lld",
						    (long long)m->id);
		sqlite3_finalize(s);
	}
	return store_tx_end(st, rc, err);
}

/* ---- curves ---------------------------------------------------------- */

#define CURVE_COLS                                                              \
	"id, motor_id, source, format, file_path, file_sha256, points_sha256, "     \
	"n_points, total_impulse_ns, window_impulse_ns, burn_time_s, "             \
	"average_thrust_n, peak_thrust_n, impulse_class, created_utc"

static void read_curve(sqlite3_stmt *s, struct store_curve *c)
{
	memset(c, 0, sizeof *c);
	c->id = sqlite3_column_int64(s, 0);
	c->motor_id = sqlite3_column_int64(s, 1);
	col_text(s, 2, c->source, sizeof c->source);
	col_text(s, 3, c->format, sizeof c->format);
	col_text(s, 4, c->file_path, sizeof c->file_path);
	col_text(s, 5, c->file_sha256, sizeof c->file_sha256);
	col_text(s, 6, c->points_sha256, sizeof c->points_sha256);
	c->n_points = (size_t)sqlite3_column_int64(s, 7);
	c->total_impulse_ns = col_real(s, 8);
	c->window_impulse_ns = col_real(s, 9);
	c->burn_time_s = col_real(s, 10);
	c->average_thrust_n = col_real(s, 11);
	c->peak_thrust_n = col_real(s, 12);
	col_text(s, 13, c->impulse_class, sizeof c->impulse_class);
	col_text(s, 14, c->created_utc, sizeof c->created_utc);
}

int store_motor_curves(struct store *st, int64_t motor_id, struct store_curve **out,
		       size_t *n, struct ad_error *err)
{
	struct store_curve *arr = NULL;
	size_t cap = 0, cnt = 0;
	sqlite3_stmt *s;
	int rc;

	*out = NULL;
	*n = 0;
	if ((rc = prep(st, "SELECT " CURVE_COLS " FROM thrust_curves WHERE motor_id = ?1 ORDER BY id",
		       &s, err)) < 0)
		return rc;
	sqlite3_bind_int64(s, 1, motor_id);
	while ((rc = sqlite3_step(s)) == SQLITE_ROW) {
		if (grow((void **)&arr, &cap, cnt, sizeof *arr) < 0) {
			sqlite3_finalize(s);
			free(arr);
			return ad_error_set(err, AD_ERR_NOMEM, "out of memory");
		}
		read_curve(s, &arr[cnt++]);
	}
	sqlite3_finalize(s);
	if (rc != SQLITE_DONE) {
		free(arr);
		return db_fail(st, err, "curves");
	}
	*out = arr;
	*n = cnt;
	return 0;
}

/* Inserts curve c of motor_id with its points; *curve_id gets the id. */
static int insert_curve(struct store *st, int64_t motor_id, const struct motor_curve *c,
			const char *source, const char *format, const char *file_path,
			const char *file_sha256, int64_t file_id, const char *psha,
			int64_t *curve_id, struct ad_error *err)
{
	static const char sql[] =
		"INSERT INTO thrust_curves (motor_id, source, format, file_path, file_sha256,"
		" import_file_id, points_sha256, n_points, total_impulse_ns, window_impulse_ns,"
		" burn_time_s, average_thrust_n, peak_thrust_n, impulse_class, created_utc)"
		" VALUES (?1,?2,?3,?4,?5,?6,?7,?8,?9,?10,?11,?12,?13,?14,?15)";
	struct store_curve stats;
	char now[40];
	sqlite3_stmt *s;
	int64_t cid;
	int rc;

	if (c->n == 0)
		return ad_error_set(err, AD_ERR_FORMAT, "%s: a thrust curve without points",
				    file_path && *file_path ? file_path : "curve");
	store_curve_stats(c->t_s, c->f_n, c->n, &stats);
	if ((rc = prep(st, sql, &s, err)) < 0)
		return rc;
	now_utc(now, sizeof now);
	sqlite3_bind_int64(s, 1, motor_id);
	bind_text(s, 2, source);
	bind_text(s, 3, format);
	bind_text(s, 4, file_path);
	bind_text(s, 5, file_sha256);
	bind_id(s, 6, file_id);
	bind_text(s, 7, psha);
	sqlite3_bind_int64(s, 8, (sqlite3_int64)c->n);
	bind_real(s, 9, stats.total_impulse_ns);
	bind_real(s, 10, stats.window_impulse_ns);
	bind_real(s, 11, stats.burn_time_s);
	bind_real(s, 12, stats.average_thrust_n);
	bind_real(s, 13, stats.peak_thrust_n);
	bind_text(s, 14, stats.impulse_class);
	bind_text(s, 15, now);
	if ((rc = step_done(st, s, err, "add curve")) < 0)
		return rc;
	cid = sqlite3_last_insert_rowid(st->db);
	if ((rc = prep(st, "INSERT INTO thrust_points (curve_id, idx, time_s, thrust_n, mass_g, cg_mm)"
			   " VALUES (?1, ?2, ?3, ?4, ?5, ?6)", &s, err)) < 0)
		return rc;
	for (size_t i = 0; i < c->n; i++) {
		sqlite3_bind_int64(s, 1, cid);
		sqlite3_bind_int64(s, 2, (sqlite3_int64)i);
		sqlite3_bind_double(s, 3, c->t_s[i]);
		sqlite3_bind_double(s, 4, c->f_n[i]);
		bind_real(s, 5, c->m_g ? c->m_g[i] : NAN);
		bind_real(s, 6, c->cg_mm ? c->cg_mm[i] : NAN);
		if (sqlite3_step(s) != SQLITE_DONE) {
			rc = db_fail(st, err, "add thrust point");
			sqlite3_finalize(s);
			return rc;
		}
		sqlite3_reset(s);
	}
	sqlite3_finalize(s);
	if (curve_id)
		*curve_id = cid;
	return 0;
}

static int find_curve_by_points(struct store *st, int64_t motor_id, const char *psha,
				int64_t *curve_id, struct ad_error *err)
{
	sqlite3_stmt *s;
	int rc = prep(st, "SELECT id FROM thrust_curves WHERE motor_id = ?1 AND points_sha256 = ?2",
		      &s, err);

	if (rc < 0)
		return rc;
	sqlite3_bind_int64(s, 1, motor_id);
	bind_text(s, 2, psha);
	rc = sqlite3_step(s);
	*curve_id = rc == SQLITE_ROW ? sqlite3_column_int64(s, 0) : 0;
	sqlite3_finalize(s);
	return rc == SQLITE_ROW || rc == SQLITE_DONE ? 0 : db_fail(st, err, "curve lookup");
}

int store_put_motor(struct store *st, const struct store_motor *m,
		    const struct motor_curve *c, const char *format,
		    const char *file_path, const char *file_sha256,
		    int64_t import_file_id, struct store_import_result *res,
		    int64_t *motor_id, int64_t *curve_id, struct ad_error *err)
{
	sqlite3_stmt *s;
	int64_t mid = 0, cid = 0;
	char psha[65];
	int rc;

	if ((rc = prep(st, "SELECT id FROM motors WHERE manufacturer = ?1 AND designation = ?2",
		       &s, err)) < 0)
		return rc;
	bind_text(s, 1, m->manufacturer);
	bind_text(s, 2, m->designation);
	rc = sqlite3_step(s);
	if (rc == SQLITE_ROW)
		mid = sqlite3_column_int64(s, 0);
	sqlite3_finalize(s);
	if (rc != SQLITE_ROW && rc != SQLITE_DONE)
		return db_fail(st, err, "motor identity");
	if (mid == 0) {
		if ((rc = insert_motor(st, m, import_file_id, &mid, err)) < 0)
			return rc;
		if (res)
			res->motors_added++;
	} else if (res) {
		res->motors_skipped++;
	}
	if (c && c->n > 0) {
		points_sha256(c, psha);
		if ((rc = find_curve_by_points(st, mid, psha, &cid, err)) < 0)
			return rc;
		if (cid) {
			if (res)
				res->curves_skipped++;
		} else {
			rc = insert_curve(st, mid, c, m->source, format, file_path, file_sha256,
					  import_file_id, psha, &cid, err);
			if (rc < 0)
				return rc;
			if (res)
				res->curves_added++;
		}
	}
	if (motor_id)
		*motor_id = mid;
	if (curve_id)
		*curve_id = cid;
	return 0;
}

int store_load_curve(struct store *st, int64_t motor_id, int64_t curve_id,
		     struct motor_curve *out, struct ad_error *err)
{
	struct store_motor m;
	sqlite3_stmt *s;
	size_t n = 0, cap = 0;
	int rc, any_extra = 0;

	motor_curve_init(out);
	if ((rc = store_get_motor(st, motor_id, &m, err)) < 0)
		return rc;
	if (curve_id <= 0) {
		if ((rc = prep(st, "SELECT min(id) FROM thrust_curves WHERE motor_id = ?1", &s, err)) < 0)
			return rc;
		sqlite3_bind_int64(s, 1, motor_id);
		if (sqlite3_step(s) == SQLITE_ROW)
			curve_id = sqlite3_column_int64(s, 0);
		sqlite3_finalize(s);
		if (curve_id <= 0)
			return ad_error_set(err, AD_ERR_NOTFOUND, "motor %s %s has no thrust curve",
					    m.manufacturer, m.designation);
	}
	ad_strlcpy(out->name, m.designation, sizeof out->name);
	/* .eng wants one word: the abbreviation, a known one, or the name without blanks */
	if (m.manufacturer_abbrev[0] && !strchr(m.manufacturer_abbrev, ' ')) {
		ad_strlcpy(out->manufacturer, m.manufacturer_abbrev, sizeof out->manufacturer);
	} else if (store_manufacturer_abbrev(m.manufacturer)) {
		ad_strlcpy(out->manufacturer, store_manufacturer_abbrev(m.manufacturer),
			   sizeof out->manufacturer);
	} else {
		size_t k = 0;
		for (const char *p = m.manufacturer; *p && k + 1 < sizeof out->manufacturer; p++)
			if (*p != ' ')
				out->manufacturer[k++] = *p;
		out->manufacturer[k] = '\0';
	}
	out->diameter_mm = isfinite(m.diameter_mm) ? m.diameter_mm : 0;
	out->length_mm = isfinite(m.length_mm) ? m.length_mm : 0;
	ad_strlcpy(out->delays, m.delays, sizeof out->delays);
	out->prop_mass_kg = isfinite(m.prop_mass_kg) ? m.prop_mass_kg : 0;
	out->total_mass_kg = isfinite(m.total_mass_kg) ? m.total_mass_kg : 0;
	snprintf(out->comment, sizeof out->comment, "%s %s (%s%s%s), from aerodaq database %s",
		 m.manufacturer, m.designation, m.source, m.cert_org[0] ? ", " : "", m.cert_org,
		 st->path);
	if ((rc = prep(st, "SELECT p.time_s, p.thrust_n, p.mass_g, p.cg_mm FROM thrust_points p"
			   " JOIN thrust_curves c ON c.id = p.curve_id"
			   " WHERE p.curve_id = ?1 AND c.motor_id = ?2 ORDER BY p.idx", &s, err)) < 0)
		return rc;
	sqlite3_bind_int64(s, 1, curve_id);
	sqlite3_bind_int64(s, 2, motor_id);
	while ((rc = sqlite3_step(s)) == SQLITE_ROW) {
		if (n == cap) {
			size_t nc = cap ? cap * 2 : 64;
			double *a = realloc(out->t_s, nc * sizeof *a);
			double *b = a ? realloc(out->f_n, nc * sizeof *b) : NULL;
			double *c = b ? realloc(out->m_g, nc * sizeof *c) : NULL;
			double *d = c ? realloc(out->cg_mm, nc * sizeof *d) : NULL;
			if (a)
				out->t_s = a;
			if (b)
				out->f_n = b;
			if (c)
				out->m_g = c;
			if (d)
				out->cg_mm = d;
			if (!d) {
				sqlite3_finalize(s);
				motor_curve_free(out);
				return ad_error_set(err, AD_ERR_NOMEM, "out of memory");
			}
			cap = nc;
		}
		out->t_s[n] = sqlite3_column_double(s, 0);
		out->f_n[n] = sqlite3_column_double(s, 1);
		out->m_g[n] = col_real(s, 2);
		out->cg_mm[n] = col_real(s, 3);
		any_extra |= isfinite(out->m_g[n]) || isfinite(out->cg_mm[n]);
		n++;
	}
	sqlite3_finalize(s);
	if (rc != SQLITE_DONE) {
		motor_curve_free(out);
		return db_fail(st, err, "thrust points");
	}
	if (n == 0) {
		motor_curve_free(out);
		return ad_error_set(err, AD_ERR_NOTFOUND, "motor #%lld has no curve #%lld",
				    (long long)motor_id, (long long)curve_id);
	}
	out->n = n;
	if (!any_extra) {
		free(out->m_g);
		free(out->cg_mm);
		out->m_g = out->cg_mm = NULL;
	}
	return 0;
}

/* ---- static tests ---------------------------------------------------- */

int store_add_static_test(struct store *st, const char *motor_name,
			  const struct motor_curve *curve,
			  const struct thrust_result *r,
			  const struct thrust_options *o,
			  const struct store_provenance *p,
			  int64_t *test_id, struct ad_error *err)
{
	static const char sql[] =
		"INSERT INTO static_tests (motor_id, curve_id, rig, run_path, run_sha256, command,"
		" options, samples, rate_hz, tare_n, drift_n_per_s, total_impulse_ns,"
		" window_impulse_ns, ignition_time_s, burnout_time_s, burn_time_s,"
		" average_thrust_n, peak_thrust_n, peak_time_s, impulse_class, percent_of_class,"
		" designation, isp_s, impulse_uncertainty_ns, stand_frequency_hz, noise_rms_n,"
		" created_utc) VALUES (?1,?2,?3,?4,?5,?6,?7,?8,?9,?10,?11,?12,?13,?14,?15,?16,"
		"?17,?18,?19,?20,?21,?22,?23,?24,?25,?26,?27)";
	struct store_motor m;
	char sha[65] = "", now[40], opts[512] = "";
	sqlite3_stmt *s;
	int64_t mid = 0, cid = 0;
	int rc;

	if (!motor_name || !curve || !r)
		return ad_error_set(err, AD_ERR_ARG, "store_add_static_test: missing argument");
	if (curve->n == 0)
		return ad_error_set(err, AD_ERR_ARG, "static test of %s: the curve has no points",
				    motor_name);
	if (p && p->run_path && (rc = store_sha256_file(p->run_path, sha, err)) < 0)
		return rc;
	if (o && !(p && p->options))
		snprintf(opts, sizeof opts,
			 "{\"tare_window_s\":%.9g,\"drift_correction\":%d,\"post_window_s\":%.9g,"
			 "\"prop_mass_kg\":%.9g,\"mass_loss\":%d,\"delay_s\":%.9g,"
			 "\"cal_rel_uncertainty\":%.9g,\"filter_kind\":%d,\"filter_hz\":%.9g,"
			 "\"notch_width_hz\":%.9g}",
			 o->tare_window_s, o->drift_correction, o->post_window_s, o->prop_mass_kg,
			 o->mass_loss, o->delay_s, o->cal_rel_uncertainty, o->filter_kind,
			 o->filter_hz, o->notch_width_hz);
	if ((rc = store_tx_begin(st, err)) < 0)
		return rc;
	rc = store_find_motor(st, motor_name, &m, err);
	if (rc == AD_ERR_NOTFOUND) {
		/* A new measured motor: header from the curve, numbers from r. */
		store_motor_init(&m);
		ad_strlcpy(m.manufacturer, curve->manufacturer[0] ? curve->manufacturer : "user",
			   sizeof m.manufacturer);
		{
			const char *full = store_manufacturer_alias(m.manufacturer);
			if (full) {
				ad_strlcpy(m.manufacturer_abbrev, m.manufacturer,
					   sizeof m.manufacturer_abbrev);
				ad_strlcpy(m.manufacturer, full, sizeof m.manufacturer);
			}
		}
		ad_strlcpy(m.designation, motor_name, sizeof m.designation);
		store_common_name(r->designation[0] ? r->designation : motor_name, m.common_name,
				  sizeof m.common_name);
		ad_strlcpy(m.impulse_class, r->impulse_class, sizeof m.impulse_class);
		m.diameter_mm = curve->diameter_mm > 0 ? curve->diameter_mm : NAN;
		m.length_mm = curve->length_mm > 0 ? curve->length_mm : NAN;
		ad_strlcpy(m.delays, curve->delays, sizeof m.delays);
		m.prop_mass_kg = curve->prop_mass_kg > 0 ? curve->prop_mass_kg : NAN;
		m.total_mass_kg = curve->total_mass_kg > 0 ? curve->total_mass_kg : NAN;
		ad_strlcpy(m.source, "measured", sizeof m.source);
		snprintf(m.note, sizeof m.note, "created by a static test%s%s",
			 p && p->run_path ? " of " : "", p && p->run_path ? p->run_path : "");
		rc = insert_motor(st, &m, 0, &m.id, err);
	}
	mid = m.id;
	if (rc == 0) {
		char psha[65];
		points_sha256(curve, psha);
		rc = find_curve_by_points(st, mid, psha, &cid, err);
		if (rc == 0 && cid == 0)
			rc = insert_curve(st, mid, curve, "measured", "static-test",
					  p && p->run_path ? p->run_path : "", sha, 0, psha, &cid,
					  err);
	}
	if (rc == 0 && (rc = prep(st, sql, &s, err)) == 0) {
		now_utc(now, sizeof now);
		sqlite3_bind_int64(s, 1, mid);
		sqlite3_bind_int64(s, 2, cid);
		bind_text(s, 3, p ? p->rig : NULL);
		bind_text(s, 4, p ? p->run_path : NULL);
		bind_text(s, 5, sha);
		bind_text(s, 6, p ? p->command : NULL);
		bind_text(s, 7, p && p->options ? p->options : opts);
		sqlite3_bind_int64(s, 8, (sqlite3_int64)r->samples);
		bind_real(s, 9, r->rate_hz);
		bind_real(s, 10, r->tare_n);
		bind_real(s, 11, r->drift_n_per_s);
		bind_real(s, 12, r->total_impulse_ns);
		bind_real(s, 13, r->window_impulse_ns);
		bind_real(s, 14, r->ignition_time_s);
		bind_real(s, 15, r->burnout_time_s);
		bind_real(s, 16, r->burn_time_s);
		bind_real(s, 17, r->average_thrust_n);
		bind_real(s, 18, r->peak_thrust_n);
		bind_real(s, 19, r->peak_time_s);
		bind_text(s, 20, r->impulse_class);
		bind_real(s, 21, r->percent_of_class);
		bind_text(s, 22, r->designation);
		bind_real(s, 23, r->isp_s);
		bind_real(s, 24, r->impulse_uncertainty_ns);
		bind_real(s, 25, r->stand_frequency_hz);
		bind_real(s, 26, r->noise_rms_n);
		bind_text(s, 27, now);
		rc = step_done(st, s, err, "add static test");
		if (rc == 0 && test_id)
			*test_id = sqlite3_last_insert_rowid(st->db);
	}
	return store_tx_end(st, rc, err);
}

int store_list_static_tests(struct store *st, struct store_static_test **out,
			    size_t *n, struct ad_error *err)
{
	static const char sql[] =
		"SELECT t.id, t.motor_id, t.curve_id, m.manufacturer || ' ' || m.designation,"
		" t.rig, t.run_path, t.run_sha256, t.command, t.options, t.created_utc,"
		" t.samples, t.rate_hz, t.tare_n, t.drift_n_per_s, t.total_impulse_ns,"
		" t.window_impulse_ns, t.ignition_time_s, t.burnout_time_s, t.burn_time_s,"
		" t.average_thrust_n, t.peak_thrust_n, t.peak_time_s, t.percent_of_class,"
		" t.isp_s, t.impulse_uncertainty_ns, t.stand_frequency_hz, t.noise_rms_n,"
		" t.impulse_class, t.designation"
		" FROM static_tests t JOIN motors m ON m.id = t.motor_id ORDER BY t.id";
	struct store_static_test *arr = NULL;
	size_t cap = 0, cnt = 0;
	sqlite3_stmt *s;
	int rc;

	*out = NULL;
	*n = 0;
	if ((rc = prep(st, sql, &s, err)) < 0)
		return rc;
	while ((rc = sqlite3_step(s)) == SQLITE_ROW) {
		struct store_static_test *t;
		double *nums;
		if (grow((void **)&arr, &cap, cnt, sizeof *arr) < 0) {
			sqlite3_finalize(s);
			free(arr);
			return ad_error_set(err, AD_ERR_NOMEM, "out of memory");
		}
		t = &arr[cnt++];
		memset(t, 0, sizeof *t);
		t->id = sqlite3_column_int64(s, 0);
		t->motor_id = sqlite3_column_int64(s, 1);
		t->curve_id = sqlite3_column_int64(s, 2);
		col_text(s, 3, t->motor_name, sizeof t->motor_name);
		col_text(s, 4, t->rig, sizeof t->rig);
		col_text(s, 5, t->run_path, sizeof t->run_path);
		col_text(s, 6, t->run_sha256, sizeof t->run_sha256);
		col_text(s, 7, t->command, sizeof t->command);
		col_text(s, 8, t->options, sizeof t->options);
		col_text(s, 9, t->created_utc, sizeof t->created_utc);
		/* samples .. noise_rms_n are consecutive doubles in the struct */
		nums = &t->samples;
		for (int i = 0; i < 17; i++)
			nums[i] = col_real(s, 10 + i);
		col_text(s, 27, t->impulse_class, sizeof t->impulse_class);
		col_text(s, 28, t->designation, sizeof t->designation);
	}
	sqlite3_finalize(s);
	if (rc != SQLITE_DONE) {
		free(arr);
		return db_fail(st, err, "static tests");
	}
	*out = arr;
	*n = cnt;
	return 0;
}

/* ---- vehicles -------------------------------------------------------- */

#define VEHICLE_COLS                                                              \
	"id, name, owner, diameter_m, length_m, empty_mass_kg, cg_m, cp_m, cd, "      \
	"cd_source, inertia_kgm2, k1_m3, k2_m4, stability_source, nozzle_cg_m, "      \
	"ref_area_m2, ref_length_m, mount_diameter_m, mount_length_m, guide_length_m, " \
	"note, created_utc, updated_utc, import_file_id"

void store_vehicle_init(struct store_vehicle *v)
{
	memset(v, 0, sizeof *v);
	v->diameter_m = v->length_m = v->empty_mass_kg = v->cg_m = v->cp_m = v->cd = NAN;
	v->inertia_kgm2 = v->k1_m3 = v->k2_m4 = v->nozzle_cg_m = NAN;
	v->ref_area_m2 = v->ref_length_m = v->mount_diameter_m = v->mount_length_m = NAN;
	v->guide_length_m = NAN;
}

static void read_vehicle(sqlite3_stmt *s, struct store_vehicle *v)
{
	store_vehicle_init(v);
	v->id = sqlite3_column_int64(s, 0);
	col_text(s, 1, v->name, sizeof v->name);
	col_text(s, 2, v->owner, sizeof v->owner);
	v->diameter_m = col_real(s, 3);
	v->length_m = col_real(s, 4);
	v->empty_mass_kg = col_real(s, 5);
	v->cg_m = col_real(s, 6);
	v->cp_m = col_real(s, 7);
	v->cd = col_real(s, 8);
	col_text(s, 9, v->cd_source, sizeof v->cd_source);
	v->inertia_kgm2 = col_real(s, 10);
	v->k1_m3 = col_real(s, 11);
	v->k2_m4 = col_real(s, 12);
	col_text(s, 13, v->stability_source, sizeof v->stability_source);
	v->nozzle_cg_m = col_real(s, 14);
	v->ref_area_m2 = col_real(s, 15);
	v->ref_length_m = col_real(s, 16);
	v->mount_diameter_m = col_real(s, 17);
	v->mount_length_m = col_real(s, 18);
	v->guide_length_m = col_real(s, 19);
	col_text(s, 20, v->note, sizeof v->note);
	col_text(s, 21, v->created_utc, sizeof v->created_utc);
	col_text(s, 22, v->updated_utc, sizeof v->updated_utc);
	v->import_file_id = sqlite3_column_int64(s, 23);
}

int store_find_vehicle(struct store *st, const char *name, struct store_vehicle *out,
		       struct ad_error *err)
{
	sqlite3_stmt *s;
	long id = 0;
	int rc;

	if (!name || !*name)
		return ad_error_set(err, AD_ERR_ARG, "empty vehicle name");
	if (name[0] == '#' && (ad_parse_long(name + 1, &id) < 0 || id <= 0))
		return ad_error_set(err, AD_ERR_ARG, "vehicle '%s': expected #ID", name);
	rc = prep(st, id ? "SELECT " VEHICLE_COLS " FROM vehicles WHERE id = ?2"
			 : "SELECT " VEHICLE_COLS " FROM vehicles WHERE name = ?1",
		  &s, err);
	if (rc < 0)
		return rc;
	if (id)
		sqlite3_bind_int64(s, 2, id);
	else
		bind_text(s, 1, name);
	rc = sqlite3_step(s);
	if (rc == SQLITE_ROW) {
		read_vehicle(s, out);
		rc = 0;
	} else if (rc == SQLITE_DONE) {
		rc = ad_error_set(err, AD_ERR_NOTFOUND,
				  "no vehicle '%s' in %s (try: aerodaq db list vehicles)", name,
				  st->path);
	} else {
		rc = db_fail(st, err, "vehicle");
	}
	sqlite3_finalize(s);
	return rc;
}

int store_list_vehicles(struct store *st, struct store_vehicle **out, size_t *n,
			struct ad_error *err)
{
	struct store_vehicle *arr = NULL;
	size_t cap = 0, cnt = 0;
	sqlite3_stmt *s;
	int rc;

	*out = NULL;
	*n = 0;
	if ((rc = prep(st, "SELECT " VEHICLE_COLS " FROM vehicles ORDER BY name", &s, err)) < 0)
		return rc;
	while ((rc = sqlite3_step(s)) == SQLITE_ROW) {
		if (grow((void **)&arr, &cap, cnt, sizeof *arr) < 0) {
			sqlite3_finalize(s);
			free(arr);
			return ad_error_set(err, AD_ERR_NOMEM, "out of memory");
		}
		read_vehicle(s, &arr[cnt++]);
	}
	sqlite3_finalize(s);
	if (rc != SQLITE_DONE) {
		free(arr);
		return db_fail(st, err, "vehicles");
	}
	*out = arr;
	*n = cnt;
	return 0;
}

static int bind_vehicle(sqlite3_stmt *s, const struct store_vehicle *v)
{
	bind_text(s, 1, v->name);
	bind_text(s, 2, v->owner);
	bind_real(s, 3, v->diameter_m);
	bind_real(s, 4, v->length_m);
	bind_real(s, 5, v->empty_mass_kg);
	bind_real(s, 6, v->cg_m);
	bind_real(s, 7, v->cp_m);
	bind_real(s, 8, v->cd);
	bind_text(s, 9, v->cd_source);
	bind_real(s, 10, v->inertia_kgm2);
	bind_real(s, 11, v->k1_m3);
	bind_real(s, 12, v->k2_m4);
	bind_text(s, 13, v->stability_source);
	bind_real(s, 14, v->nozzle_cg_m);
	bind_real(s, 15, v->ref_area_m2);
	bind_real(s, 16, v->ref_length_m);
	bind_real(s, 17, v->mount_diameter_m);
	bind_real(s, 18, v->mount_length_m);
	bind_real(s, 19, v->guide_length_m);
	bind_text(s, 20, v->note);
	return 21;
}

int store_add_vehicle(struct store *st, const struct store_vehicle *v, int64_t *id,
		      struct ad_error *err)
{
	static const char sql[] =
		"INSERT INTO vehicles (name, owner, diameter_m, length_m, empty_mass_kg, cg_m,"
		" cp_m, cd, cd_source, inertia_kgm2, k1_m3, k2_m4, stability_source, nozzle_cg_m,"
		" ref_area_m2, ref_length_m, mount_diameter_m, mount_length_m, guide_length_m,"
		" note, created_utc, updated_utc) VALUES (?1,?2,?3,?4,?5,?6,?7,?8,?9,?10,?11,?12,"
		"?13,?14,?15,?16,?17,?18,?19,?20,?21,?21)";
	char now[40];
	sqlite3_stmt *s;
	int rc, i;

	if (!v->name[0])
		return ad_error_set(err, AD_ERR_ARG, "a vehicle needs a name");
	if ((rc = store_tx_begin(st, err)) < 0)
		return rc;
	if ((rc = prep(st, sql, &s, err)) == 0) {
		i = bind_vehicle(s, v);
		now_utc(now, sizeof now);
		bind_text(s, i, now);
		rc = sqlite3_step(s);
		if (rc == SQLITE_CONSTRAINT_UNIQUE)
			rc = ad_error_set(err, AD_ERR_ARG, "vehicle '%s' already exists (use db edit)",
					  v->name);
		else if (rc != SQLITE_DONE)
			rc = db_fail(st, err, "add vehicle");
		else
			rc = 0;
		sqlite3_finalize(s);
		if (rc == 0 && id)
			*id = sqlite3_last_insert_rowid(st->db);
	}
	return store_tx_end(st, rc, err);
}

int store_update_vehicle(struct store *st, const struct store_vehicle *v,
			 struct ad_error *err)
{
	static const char sql[] =
		"UPDATE vehicles SET name = ?1, owner = ?2, diameter_m = ?3, length_m = ?4,"
		" empty_mass_kg = ?5, cg_m = ?6, cp_m = ?7, cd = ?8, cd_source = ?9,"
		" inertia_kgm2 = ?10, k1_m3 = ?11, k2_m4 = ?12, stability_source = ?13,"
		" nozzle_cg_m = ?14, ref_area_m2 = ?15, ref_length_m = ?16, mount_diameter_m = ?17,"
		" mount_length_m = ?18, guide_length_m = ?19, note = ?20, updated_utc = ?21"
		" WHERE id = ?22";
	char now[40];
	sqlite3_stmt *s;
	int rc, i;

	if (!v->name[0])
		return ad_error_set(err, AD_ERR_ARG, "a vehicle needs a name");
	if ((rc = store_tx_begin(st, err)) < 0)
		return rc;
	if ((rc = prep(st, sql, &s, err)) == 0) {
		i = bind_vehicle(s, v);
		now_utc(now, sizeof now);
		bind_text(s, i++, now);
		sqlite3_bind_int64(s, i, v->id);
		rc = sqlite3_step(s);
		if (rc == SQLITE_CONSTRAINT_UNIQUE)
			rc = ad_error_set(err, AD_ERR_ARG, "vehicle '%s' already exists", v->name);
		else if (rc != SQLITE_DONE)
			rc = db_fail(st, err, "update vehicle");
		else
			rc = sqlite3_changes(st->db) == 1
				     ? 0
				     : ad_error_set(err, AD_ERR_NOTFOUND, "no vehicle #%lld",
						    (long long)v->id);
		sqlite3_finalize(s);
	}
	return store_tx_end(st, rc, err);
}

int store_set_vehicle_cd(struct store *st, int64_t vehicle_id, double cd,
			 const char *cd_source, struct ad_error *err)
{
	sqlite3_stmt *s;
	char now[40];
	int rc;

	if (!isfinite(cd) || cd <= 0 || cd > 10)
		return ad_error_set(err, AD_ERR_RANGE, "Cd %g: expected 0 < Cd <= 10", cd);
	if ((rc = store_tx_begin(st, err)) < 0)
		return rc;
	if ((rc = prep(st, "UPDATE vehicles SET cd = ?1, cd_source = ?2, updated_utc = ?3"
			   " WHERE id = ?4", &s, err)) == 0) {
		now_utc(now, sizeof now);
		sqlite3_bind_double(s, 1, cd);
		bind_text(s, 2, cd_source);
		bind_text(s, 3, now);
		sqlite3_bind_int64(s, 4, vehicle_id);
		rc = step_done(st, s, err, "set Cd");
		if (rc == 0 && sqlite3_changes(st->db) != 1)
			rc = ad_error_set(err, AD_ERR_NOTFOUND, "no vehicle #%lld",
					  (long long)vehicle_id);
	}
	return store_tx_end(st, rc, err);
}

/* ---- balance runs ---------------------------------------------------- */

int store_add_balance_run(struct store *st, const char *vehicle_name,
			  const struct store_balance_run *b,
			  const struct store_provenance *p, int update_vehicle,
			  int64_t *run_id, struct ad_error *err)
{
	static const char sql[] =
		"INSERT INTO balance_runs (vehicle_id, rig, run_path, run_sha256, command, options,"
		" airspeed_mps, rho_kg_m3, damped_frequency_hz, natural_frequency_hz,"
		" damping_rate_per_s, damping_ratio, damping_ratio_stderr, c1_nm_per_rad,"
		" c2_nms_per_rad, inertia_kgm2, k1_m3, k2_m4, coulomb_friction_rad, releases,"
		" result_json, created_utc) VALUES (?1,?2,?3,?4,?5,?6,?7,?8,?9,?10,?11,?12,?13,"
		"?14,?15,?16,?17,?18,?19,?20,?21,?22)";
	struct store_vehicle v;
	char sha[65] = "", now[40];
	sqlite3_stmt *s;
	int64_t rid = 0;
	int rc;

	if (!vehicle_name || !b)
		return ad_error_set(err, AD_ERR_ARG, "store_add_balance_run: missing argument");
	if (p && p->run_path && (rc = store_sha256_file(p->run_path, sha, err)) < 0)
		return rc;
	if ((rc = store_tx_begin(st, err)) < 0)
		return rc;
	rc = store_find_vehicle(st, vehicle_name, &v, err);
	if (rc == AD_ERR_NOTFOUND && vehicle_name[0] != '#') {
		store_vehicle_init(&v);
		ad_strlcpy(v.name, vehicle_name, sizeof v.name);
		ad_strlcpy(v.note, "created by a balance run", sizeof v.note);
		rc = store_add_vehicle(st, &v, &v.id, err);
	}
	if (rc == 0 && (rc = prep(st, sql, &s, err)) == 0) {
		now_utc(now, sizeof now);
		sqlite3_bind_int64(s, 1, v.id);
		bind_text(s, 2, p ? p->rig : NULL);
		bind_text(s, 3, p ? p->run_path : NULL);
		bind_text(s, 4, sha);
		bind_text(s, 5, p ? p->command : NULL);
		bind_text(s, 6, p ? p->options : NULL);
		bind_real(s, 7, b->airspeed_mps);
		bind_real(s, 8, b->rho_kg_m3);
		bind_real(s, 9, b->damped_frequency_hz);
		bind_real(s, 10, b->natural_frequency_hz);
		bind_real(s, 11, b->damping_rate_per_s);
		bind_real(s, 12, b->damping_ratio);
		bind_real(s, 13, b->damping_ratio_stderr);
		bind_real(s, 14, b->c1_nm_per_rad);
		bind_real(s, 15, b->c2_nms_per_rad);
		bind_real(s, 16, b->inertia_kgm2);
		bind_real(s, 17, b->k1_m3);
		bind_real(s, 18, b->k2_m4);
		bind_real(s, 19, b->coulomb_friction_rad);
		bind_real(s, 20, b->releases);
		bind_text(s, 21, b->result_json);
		bind_text(s, 22, now);
		rc = step_done(st, s, err, "add balance run");
		rid = sqlite3_last_insert_rowid(st->db);
	}
	if (rc == 0 && update_vehicle) {
		if (isfinite(b->inertia_kgm2))
			v.inertia_kgm2 = b->inertia_kgm2;
		if (isfinite(b->k1_m3))
			v.k1_m3 = b->k1_m3;
		if (isfinite(b->k2_m4))
			v.k2_m4 = b->k2_m4;
		snprintf(v.stability_source, sizeof v.stability_source,
			 "balance run #%lld (%.40s, %.1f m/s)", (long long)rid,
			 p && p->run_path ? p->run_path : "no run file", b->airspeed_mps);
		rc = store_update_vehicle(st, &v, err);
	}
	if (rc == 0 && run_id)
		*run_id = rid;
	return store_tx_end(st, rc, err);
}

int store_list_balance_runs(struct store *st, int64_t vehicle_id,
			    struct store_balance_run **out, size_t *n,
			    struct ad_error *err)
{
	static const char sql[] =
		"SELECT id, vehicle_id, airspeed_mps, rho_kg_m3, damped_frequency_hz,"
		" natural_frequency_hz, damping_rate_per_s, damping_ratio, damping_ratio_stderr,"
		" c1_nm_per_rad, c2_nms_per_rad, inertia_kgm2, k1_m3, k2_m4, coulomb_friction_rad,"
		" releases, run_path, run_sha256, command, created_utc"
		" FROM balance_runs WHERE ?1 = 0 OR vehicle_id = ?1 ORDER BY id";
	struct store_balance_run *arr = NULL;
	size_t cap = 0, cnt = 0;
	sqlite3_stmt *s;
	int rc;

	*out = NULL;
	*n = 0;
	if ((rc = prep(st, sql, &s, err)) < 0)
		return rc;
	sqlite3_bind_int64(s, 1, vehicle_id);
	while ((rc = sqlite3_step(s)) == SQLITE_ROW) {
		struct store_balance_run *b;
		if (grow((void **)&arr, &cap, cnt, sizeof *arr) < 0) {
			sqlite3_finalize(s);
			free(arr);
			return ad_error_set(err, AD_ERR_NOMEM, "out of memory");
		}
		b = &arr[cnt++];
		memset(b, 0, sizeof *b);
		b->id = sqlite3_column_int64(s, 0);
		b->vehicle_id = sqlite3_column_int64(s, 1);
		b->airspeed_mps = col_real(s, 2);
		b->rho_kg_m3 = col_real(s, 3);
		b->damped_frequency_hz = col_real(s, 4);
		b->natural_frequency_hz = col_real(s, 5);
		b->damping_rate_per_s = col_real(s, 6);
		b->damping_ratio = col_real(s, 7);
		b->damping_ratio_stderr = col_real(s, 8);
		b->c1_nm_per_rad = col_real(s, 9);
		b->c2_nms_per_rad = col_real(s, 10);
		b->inertia_kgm2 = col_real(s, 11);
		b->k1_m3 = col_real(s, 12);
		b->k2_m4 = col_real(s, 13);
		b->coulomb_friction_rad = col_real(s, 14);
		b->releases = col_real(s, 15);
		col_text(s, 16, b->run_path, sizeof b->run_path);
		col_text(s, 17, b->run_sha256, sizeof b->run_sha256);
		col_text(s, 18, b->command, sizeof b->command);
		col_text(s, 19, b->created_utc, sizeof b->created_utc);
	}
	sqlite3_finalize(s);
	if (rc != SQLITE_DONE) {
		free(arr);
		return db_fail(st, err, "balance runs");
	}
	*out = arr;
	*n = cnt;
	return 0;
}

/* ---- flights --------------------------------------------------------- */

void store_flight_init(struct store_flight *f)
{
	memset(f, 0, sizeof *f);
	f->site_altitude_m = f->site_temperature_c = f->delay_s = f->liftoff_mass_kg = NAN;
	f->diameter_m = f->length_m = f->apogee_m = f->apogee_error_pct = NAN;
}

#define FLIGHT_COLS                                                                 \
	"f.id, f.vehicle_id, f.motor_id, v.name, f.motor_name, f.date, f.site, "         \
	"f.site_altitude_m, f.site_temperature_c, f.delay_s, f.liftoff_mass_kg, "        \
	"f.diameter_m, f.length_m, f.apogee_m, f.apogee_error_pct, f.apogee_method, "    \
	"f.source, f.note, f.created_utc, f.import_file_id"

static void read_flight(sqlite3_stmt *s, struct store_flight *f)
{
	store_flight_init(f);
	f->id = sqlite3_column_int64(s, 0);
	f->vehicle_id = sqlite3_column_int64(s, 1);
	f->motor_id = sqlite3_column_int64(s, 2);	/* NULL reads 0 */
	col_text(s, 3, f->vehicle_name, sizeof f->vehicle_name);
	col_text(s, 4, f->motor_name, sizeof f->motor_name);
	col_text(s, 5, f->date, sizeof f->date);
	col_text(s, 6, f->site, sizeof f->site);
	f->site_altitude_m = col_real(s, 7);
	f->site_temperature_c = col_real(s, 8);
	f->delay_s = col_real(s, 9);
	f->liftoff_mass_kg = col_real(s, 10);
	f->diameter_m = col_real(s, 11);
	f->length_m = col_real(s, 12);
	f->apogee_m = col_real(s, 13);
	f->apogee_error_pct = col_real(s, 14);
	col_text(s, 15, f->apogee_method, sizeof f->apogee_method);
	col_text(s, 16, f->source, sizeof f->source);
	col_text(s, 17, f->note, sizeof f->note);
	col_text(s, 18, f->created_utc, sizeof f->created_utc);
	f->import_file_id = sqlite3_column_int64(s, 19);
}

static int bind_flight(sqlite3_stmt *s, const struct store_flight *f, int64_t motor_id)
{
	sqlite3_bind_int64(s, 1, f->vehicle_id);
	bind_id(s, 2, motor_id);
	bind_text(s, 3, f->motor_name);
	bind_text(s, 4, f->date);
	bind_text(s, 5, f->site);
	bind_real(s, 6, f->site_altitude_m);
	bind_real(s, 7, f->site_temperature_c);
	bind_real(s, 8, f->delay_s);
	bind_real(s, 9, f->liftoff_mass_kg);
	bind_real(s, 10, f->diameter_m);
	bind_real(s, 11, f->length_m);
	bind_real(s, 12, f->apogee_m);
	bind_real(s, 13, f->apogee_error_pct);
	bind_text(s, 14, f->apogee_method);
	bind_text(s, 15, f->source);
	bind_text(s, 16, f->note);
	return 17;
}

/* The motor of a flight: its id, or its name if that resolves to one motor. */
static int flight_motor(struct store *st, const struct store_flight *f, int64_t *motor_id,
			struct ad_error *err)
{
	struct store_motor m;
	struct ad_error e2 = AD_ERROR_INIT(ad_error_log(err));
	int rc;

	*motor_id = f->motor_id;
	if (f->motor_id > 0 || !f->motor_name[0])
		return 0;
	ad_error_clear(&e2);
	rc = store_find_motor(st, f->motor_name, &m, &e2);
	if (rc == 0)
		*motor_id = m.id;
	else if (rc == AD_ERR_NOTFOUND || rc == AD_ERR_AMBIGUOUS)
		ad_info(err, "flight motor '%s' kept as text: %s", f->motor_name, e2.msg);
	else
		return ad_error_set(err, rc, "%s", e2.msg);
	return 0;
}

int store_add_flight(struct store *st, const struct store_flight *f, int64_t *id,
		     struct ad_error *err)
{
	static const char sql[] =
		"INSERT INTO flights (vehicle_id, motor_id, motor_name, date, site, site_altitude_m,"
		" site_temperature_c, delay_s, liftoff_mass_kg, diameter_m, length_m, apogee_m,"
		" apogee_error_pct, apogee_method, source, note, created_utc)"
		" VALUES (?1,?2,?3,?4,?5,?6,?7,?8,?9,?10,?11,?12,?13,?14,?15,?16,?17)";
	char now[40];
	sqlite3_stmt *s;
	int64_t mid;
	int rc, i;

	if (f->vehicle_id <= 0)
		return ad_error_set(err, AD_ERR_ARG, "a flight needs a vehicle");
	if (f->motor_id <= 0 && !f->motor_name[0])
		return ad_error_set(err, AD_ERR_ARG, "a flight needs a motor (id or name)");
	if ((rc = store_tx_begin(st, err)) < 0)
		return rc;
	rc = flight_motor(st, f, &mid, err);
	if (rc == 0 && (rc = prep(st, sql, &s, err)) == 0) {
		i = bind_flight(s, f, mid);
		now_utc(now, sizeof now);
		bind_text(s, i, now);
		rc = sqlite3_step(s);
		if (rc == SQLITE_CONSTRAINT_FOREIGNKEY)
			rc = ad_error_set(err, AD_ERR_NOTFOUND, "flight: no vehicle #%lld or motor #%lld",
					  (long long)f->vehicle_id, (long long)mid);
		else if (rc != SQLITE_DONE)
			rc = db_fail(st, err, "add flight");
		else
			rc = 0;
		sqlite3_finalize(s);
		if (rc == 0 && id)
			*id = sqlite3_last_insert_rowid(st->db);
	}
	return store_tx_end(st, rc, err);
}

int store_update_flight(struct store *st, const struct store_flight *f,
			struct ad_error *err)
{
	static const char sql[] =
		"UPDATE flights SET vehicle_id = ?1, motor_id = ?2, motor_name = ?3, date = ?4,"
		" site = ?5, site_altitude_m = ?6, site_temperature_c = ?7, delay_s = ?8,"
		" liftoff_mass_kg = ?9, diameter_m = ?10, length_m = ?11, apogee_m = ?12,"
		" apogee_error_pct = ?13, apogee_method = ?14, source = ?15, note = ?16"
		" WHERE id = ?17";
	sqlite3_stmt *s;
	int64_t mid;
	int rc, i;

	if ((rc = store_tx_begin(st, err)) < 0)
		return rc;
	rc = flight_motor(st, f, &mid, err);
	if (rc == 0 && (rc = prep(st, sql, &s, err)) == 0) {
		i = bind_flight(s, f, mid);
		sqlite3_bind_int64(s, i, f->id);
		rc = step_done(st, s, err, "update flight");
		if (rc == 0 && sqlite3_changes(st->db) != 1)
			rc = ad_error_set(err, AD_ERR_NOTFOUND, "no flight #%lld", (long long)f->id);
	}
	return store_tx_end(st, rc, err);
}

int store_list_flights(struct store *st, int64_t vehicle_id, struct store_flight **out,
		       size_t *n, struct ad_error *err)
{
	struct store_flight *arr = NULL;
	size_t cap = 0, cnt = 0;
	sqlite3_stmt *s;
	int rc;

	*out = NULL;
	*n = 0;
	if ((rc = prep(st, "SELECT " FLIGHT_COLS " FROM flights f JOIN vehicles v ON v.id = f.vehicle_id"
			   " WHERE ?1 = 0 OR f.vehicle_id = ?1 ORDER BY f.date, f.id", &s, err)) < 0)
		return rc;
	sqlite3_bind_int64(s, 1, vehicle_id);
	while ((rc = sqlite3_step(s)) == SQLITE_ROW) {
		if (grow((void **)&arr, &cap, cnt, sizeof *arr) < 0) {
			sqlite3_finalize(s);
			free(arr);
			return ad_error_set(err, AD_ERR_NOMEM, "out of memory");
		}
		read_flight(s, &arr[cnt++]);
	}
	sqlite3_finalize(s);
	if (rc != SQLITE_DONE) {
		free(arr);
		return db_fail(st, err, "flights");
	}
	*out = arr;
	*n = cnt;
	return 0;
}

int store_flight_exists(struct store *st, const struct store_flight *f, int *exists,
			struct ad_error *err)
{
	sqlite3_stmt *s;
	int rc = prep(st, "SELECT 1 FROM flights WHERE vehicle_id = ?1 AND date = ?2"
			  " AND motor_name = ?3 AND apogee_m IS ?4", &s, err);

	if (rc < 0)
		return rc;
	sqlite3_bind_int64(s, 1, f->vehicle_id);
	bind_text(s, 2, f->date);
	bind_text(s, 3, f->motor_name);
	bind_real(s, 4, f->apogee_m);
	rc = sqlite3_step(s);
	*exists = rc == SQLITE_ROW;
	sqlite3_finalize(s);
	return rc == SQLITE_ROW || rc == SQLITE_DONE ? 0 : db_fail(st, err, "flight lookup");
}

int store_set_import_file(struct store *st, const char *table, int64_t id, int64_t file_id,
			  struct ad_error *err)
{
	char sql[96];
	sqlite3_stmt *s;
	int rc;

	snprintf(sql, sizeof sql, "UPDATE %s SET import_file_id = ?1 WHERE id = ?2",
		 strcmp(table, "vehicles") == 0 ? "vehicles" : "flights");
	if ((rc = prep(st, sql, &s, err)) < 0)
		return rc;
	bind_id(s, 1, file_id);
	sqlite3_bind_int64(s, 2, id);
	return step_done(st, s, err, "import provenance");
}

int store_link_flights(struct store *st, size_t *linked, struct ad_error *err)
{
	struct store_flight *fl = NULL;
	size_t n = 0;
	int rc;

	*linked = 0;
	if ((rc = store_list_flights(st, 0, &fl, &n, err)) < 0)
		return rc;
	for (size_t i = 0; i < n && rc == 0; i++) {
		struct store_motor m;
		struct ad_error e2 = AD_ERROR_INIT(ad_error_log(err));
		sqlite3_stmt *s;
		if (fl[i].motor_id > 0 || !fl[i].motor_name[0])
			continue;
		if (store_find_motor(st, fl[i].motor_name, &m, &e2) != 0)
			continue;
		if ((rc = prep(st, "UPDATE flights SET motor_id = ?1 WHERE id = ?2", &s, err)) < 0)
			break;
		sqlite3_bind_int64(s, 1, m.id);
		sqlite3_bind_int64(s, 2, fl[i].id);
		if ((rc = step_done(st, s, err, "link flight")) == 0)
			(*linked)++;
	}
	free(fl);
	return rc;
}

/* ---- removing -------------------------------------------------------- */

/* Counts rows of table where col = id (for "what depends on it"). */
static int count_refs(struct store *st, const char *table, const char *col, int64_t id,
		      long long *n, struct ad_error *err)
{
	char sql[128];
	sqlite3_stmt *s;
	int rc;

	snprintf(sql, sizeof sql, "SELECT count(*) FROM %s WHERE %s = ?1", table, col);
	if ((rc = prep(st, sql, &s, err)) < 0)
		return rc;
	sqlite3_bind_int64(s, 1, id);
	rc = sqlite3_step(s);
	*n = rc == SQLITE_ROW ? sqlite3_column_int64(s, 0) : 0;
	sqlite3_finalize(s);
	return rc == SQLITE_ROW ? 0 : db_fail(st, err, "count");
}

static int delete_row(struct store *st, const char *table, int64_t id, const char *what,
		      struct ad_error *err)
{
	char sql[96];
	sqlite3_stmt *s;
	int rc;

	snprintf(sql, sizeof sql, "DELETE FROM %s WHERE id = ?1", table);
	if ((rc = prep(st, sql, &s, err)) < 0)
		return rc;
	sqlite3_bind_int64(s, 1, id);
	rc = sqlite3_step(s);
	sqlite3_finalize(s);
	if (rc == SQLITE_CONSTRAINT_FOREIGNKEY)
		return ad_error_set(err, AD_ERR_ARG, "%s #%lld: other records depend on it",
				    what, (long long)id);
	if (rc != SQLITE_DONE)
		return db_fail(st, err, "remove");
	if (sqlite3_changes(st->db) != 1)
		return ad_error_set(err, AD_ERR_NOTFOUND, "no %s #%lld", what, (long long)id);
	return 0;
}

int store_remove_motor(struct store *st, int64_t motor_id, struct ad_error *err)
{
	long long tests = 0, flights = 0;
	int rc;

	if ((rc = store_tx_begin(st, err)) < 0)
		return rc;
	rc = count_refs(st, "static_tests", "motor_id", motor_id, &tests, err);
	if (rc == 0)
		rc = count_refs(st, "flights", "motor_id", motor_id, &flights, err);
	if (rc == 0 && (tests || flights))
		rc = ad_error_set(err, AD_ERR_ARG,
				  "motor #%lld not removed: %lld static test(s) and %lld flight(s) "
				  "depend on it; remove those first",
				  (long long)motor_id, tests, flights);
	if (rc == 0)
		rc = delete_row(st, "motors", motor_id, "motor", err);
	return store_tx_end(st, rc, err);
}

int store_remove_vehicle(struct store *st, int64_t vehicle_id, struct ad_error *err)
{
	long long runs = 0, flights = 0;
	int rc;

	if ((rc = store_tx_begin(st, err)) < 0)
		return rc;
	rc = count_refs(st, "balance_runs", "vehicle_id", vehicle_id, &runs, err);
	if (rc == 0)
		rc = count_refs(st, "flights", "vehicle_id", vehicle_id, &flights, err);
	if (rc == 0 && (runs || flights))
		rc = ad_error_set(err, AD_ERR_ARG,
				  "vehicle #%lld not removed: %lld flight(s) and %lld balance run(s) "
				  "depend on it; remove those first",
				  (long long)vehicle_id, flights, runs);
	if (rc == 0)
		rc = delete_row(st, "vehicles", vehicle_id, "vehicle", err);
	return store_tx_end(st, rc, err);
}

int store_remove_flight(struct store *st, int64_t flight_id, struct ad_error *err)
{
	int rc = store_tx_begin(st, err);

	if (rc < 0)
		return rc;
	rc = delete_row(st, "flights", flight_id, "flight", err);
	return store_tx_end(st, rc, err);
}

/* A static test goes with its curve unless another test or import shares it. */
int store_remove_static_test(struct store *st, int64_t test_id, struct ad_error *err)
{
	sqlite3_stmt *s;
	int64_t cid = 0;
	long long others = 0;
	int rc = store_tx_begin(st, err);

	if (rc < 0)
		return rc;
	if ((rc = prep(st, "SELECT curve_id FROM static_tests WHERE id = ?1", &s, err)) == 0) {
		sqlite3_bind_int64(s, 1, test_id);
		if (sqlite3_step(s) == SQLITE_ROW)
			cid = sqlite3_column_int64(s, 0);
		sqlite3_finalize(s);
	}
	if (rc == 0)
		rc = delete_row(st, "static_tests", test_id, "static test", err);
	if (rc == 0 && cid)
		rc = count_refs(st, "static_tests", "curve_id", cid, &others, err);
	if (rc == 0 && cid && others == 0)
		rc = delete_row(st, "thrust_curves", cid, "curve", err);
	return store_tx_end(st, rc, err);
}

int store_remove_balance_run(struct store *st, int64_t run_id, struct ad_error *err)
{
	int rc = store_tx_begin(st, err);

	if (rc < 0)
		return rc;
	rc = delete_row(st, "balance_runs", run_id, "balance run", err);
	return store_tx_end(st, rc, err);
}

/* ---- import ---------------------------------------------------------- */

int store_import_file_find(struct store *st, const char *sha256, int64_t *id,
			   struct ad_error *err)
{
	sqlite3_stmt *s;
	int rc = prep(st, "SELECT id FROM import_files WHERE sha256 = ?1", &s, err);

	if (rc < 0)
		return rc;
	bind_text(s, 1, sha256);
	rc = sqlite3_step(s);
	*id = rc == SQLITE_ROW ? sqlite3_column_int64(s, 0) : 0;
	sqlite3_finalize(s);
	return rc == SQLITE_ROW || rc == SQLITE_DONE ? 0 : db_fail(st, err, "import files");
}

int store_import_file_add(struct store *st, const char *path, const char *sha256,
			  const char *kind, int64_t *id, struct ad_error *err)
{
	sqlite3_stmt *s;
	char now[40];
	int rc = prep(st, "INSERT INTO import_files (path, sha256, kind, imported_utc)"
			  " VALUES (?1, ?2, ?3, ?4)", &s, err);

	if (rc < 0)
		return rc;
	now_utc(now, sizeof now);
	bind_text(s, 1, path);
	bind_text(s, 2, sha256);
	bind_text(s, 3, kind);
	bind_text(s, 4, now);
	rc = step_done(st, s, err, "import file");
	if (rc == 0)
		*id = sqlite3_last_insert_rowid(st->db);
	return rc;
}

/* What a file is: by extension, then by its first non-blank byte. */
static const char *import_kind(const char *path, struct ad_error *err)
{
	const char *dot = strrchr(path, '.');
	FILE *f;
	int c;

	if (dot && strcasecmp(dot, ".eng") == 0)
		return "RASP";
	if (dot && strcasecmp(dot, ".rse") == 0)
		return "RockSim";
	if (dot && strcasecmp(dot, ".ini") == 0)
		return "aerodaq-records";
	f = fopen(path, "rb");
	if (!f) {
		ad_error_set(err, AD_ERR_IO, "%s: %s", path, strerror(errno));
		return NULL;
	}
	while ((c = fgetc(f)) != EOF && (c == ' ' || c == '\t' || c == '\n' || c == '\r'))
		;
	fclose(f);
	if (c == '[')	/* a JSON array, whatever the extension */
		return "thrustcurve-db";
	ad_error_set(err, AD_ERR_FORMAT,
		     "%s:1: expected a RASP .eng, RockSim .rse, thrustcurve-db .json or aerodaq "
		     "records .ini file",
		     path);
	return NULL;
}

int store_import(struct store *st, const char *path, struct store_import_result *res,
		 struct ad_error *err)
{
	struct store_import_result local;
	const char *kind;
	char sha[65];
	int64_t fid = 0;
	int rc;

	if (!res)
		res = &local;
	memset(res, 0, sizeof *res);
	if (!(kind = import_kind(path, err)))
		return err ? err->code : AD_ERR_FORMAT;
	ad_strlcpy(res->kind, kind, sizeof res->kind);
	if ((rc = store_sha256_file(path, sha, err)) < 0)
		return rc;
	if ((rc = store_tx_begin(st, err)) < 0)
		return rc;
	rc = store_import_file_find(st, sha, &fid, err);
	if (rc == 0 && fid) {
		res->already_imported = 1;
		return store_tx_end(st, 0, err);
	}
	if (rc == 0)
		rc = store_import_file_add(st, path, sha, kind, &fid, err);
	if (rc == 0) {
		if (strcmp(kind, "RASP") == 0)
			rc = store_import_motor_file(st, path, sha, fid, 0, res, err);
		else if (strcmp(kind, "RockSim") == 0)
			rc = store_import_motor_file(st, path, sha, fid, 1, res, err);
		else if (strcmp(kind, "thrustcurve-db") == 0)
			rc = store_import_tcdb(st, path, sha, fid, res, err);
		else
			rc = store_import_records(st, path, fid, res, err);
	}
	if (rc == 0)
		rc = store_link_flights(st, &res->flights_linked, err);
	return store_tx_end(st, rc, err);
}

/* ---- summary --------------------------------------------------------- */

int store_count(struct store *st, struct store_counts *c, struct ad_error *err)
{
	static const char *const tables[] = { "motors", "thrust_curves", "thrust_points",
					      "static_tests", "vehicles", "balance_runs",
					      "flights", "import_files" };
	size_t *dst[] = { &c->motors, &c->curves, &c->points, &c->static_tests,
			  &c->vehicles, &c->balance_runs, &c->flights, &c->import_files };
	char sql[64];
	long long v;
	int rc;

	for (size_t i = 0; i < AD_ARRAY_SIZE(tables); i++) {
		snprintf(sql, sizeof sql, "SELECT count(*) FROM %s", tables[i]);
		if ((rc = pragma_int(st, sql, &v, err)) < 0)
			return rc;
		*dst[i] = (size_t)v;
	}
	return 0;
}

int store_integrity_check(struct store *st, struct ad_error *err)
{
	sqlite3_stmt *s;
	int rc = prep(st, "PRAGMA integrity_check(1)", &s, err);

	if (rc < 0)
		return rc;
	rc = sqlite3_step(s);
	if (rc != SQLITE_ROW || strcmp((const char *)sqlite3_column_text(s, 0), "ok") != 0) {
		ad_error_set(err, AD_ERR_DB, "%s: integrity_check: %s", st->path,
			     rc == SQLITE_ROW ? (const char *)sqlite3_column_text(s, 0)
					      : sqlite3_errmsg(st->db));
		sqlite3_finalize(s);
		return AD_ERR_DB;
	}
	sqlite3_finalize(s);
	/* Foreign keys too: integrity_check does not look at them. */
	if ((rc = prep(st, "PRAGMA foreign_key_check", &s, err)) < 0)
		return rc;
	rc = sqlite3_step(s);
	if (rc == SQLITE_ROW) {
		ad_error_set(err, AD_ERR_DB, "%s: foreign_key_check: a row of %s has no parent",
			     st->path, (const char *)sqlite3_column_text(s, 0));
		sqlite3_finalize(s);
		return AD_ERR_DB;
	}
	sqlite3_finalize(s);
	return rc == SQLITE_DONE ? 0 : db_fail(st, err, "foreign_key_check");
}
