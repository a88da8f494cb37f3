/*
 * store_core.c - opening, checking, migrating and locking the database
 * file (store_core.h). docs/schema.md documents the rules.
 *
 * Nothing is written to a file before it is known to be an aerodaq
 * database of a version this program understands (or an empty file).
 */
#include "analysis/db/store_core_int.h"

#include <errno.h>
#include <limits.h>
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include <unistd.h>

#include <nettle/sha2.h>

#include "common/log.h"
#include "common/util.h"
#include "common/version.h"

/* Polling interval of a waiting writer, s: well under an import's pause between batches. */
#define STORE_WAIT_POLL_S 0.002

/* ---- crash detection ------------------------------------------------ */

/*
 * SQLite reports through its error log (sqlite.org/rescode.html,
 * SQLITE_NOTICE_RECOVER_WAL) when the first connection to a file finds a
 * write-ahead log that the last process left behind without closing: a
 * crash or a kill. The log is process-wide by SQLite's design; the hook
 * only marks the connection that this thread is opening, so two stores
 * never see each other's recovery.
 */
static _Thread_local struct store *store_opening;
static pthread_once_t store_log_once = PTHREAD_ONCE_INIT;

static void store_sqlite_log(void *arg, int code, const char *msg)
{
	(void)arg;
	(void)msg;
	if ((code == SQLITE_NOTICE_RECOVER_WAL || code == SQLITE_NOTICE_RECOVER_ROLLBACK) &&
	    store_opening)
		store_opening->recovered = 1;
}

static void store_install_log(void)
{
	/* Fails (harmlessly: no crash detection) if SQLite was initialised before. */
	sqlite3_config(SQLITE_CONFIG_LOG, store_sqlite_log, NULL);
}

/* ---- errors ---------------------------------------------------------- */

/* Why a path cannot be written, in words ("" when it can). */
static void explain_access(const char *path, char *buf, size_t size)
{
	char dir[PATH_MAX];
	char *slash;

	buf[0] = '\0';
	if (ad_strlcpy(dir, path, sizeof dir) >= sizeof dir)
		return;
	slash = strrchr(dir, '/');
	if (slash == dir)
		dir[1] = '\0';
	else if (slash)
		*slash = '\0';
	else
		ad_strlcpy(dir, ".", sizeof dir);
	if (access(dir, W_OK) != 0)
		snprintf(buf, size,
			 "the directory %s is not writable by this user, and SQLite keeps the "
			 "files %s-wal and %s-shm beside the database even to read it; "
			 "copy the database to a directory you may write, or ask its owner",
			 dir, path, path);
	else if (access(path, F_OK) == 0 && access(path, W_OK) != 0)
		snprintf(buf, size, "the file is read-only for this user (its permissions)");
}

int store_db_fail(struct store *st, struct ad_error *err, const char *what)
{
	int code = sqlite3_extended_errcode(st->db), prim = code & 0xff;
	char why[PATH_MAX * 3 + 256];

	switch (prim) {
	case SQLITE_CORRUPT:
	case SQLITE_NOTADB:
		return ad_error_set(err, AD_ERR_FORMAT,
				    "%s: %s: corrupt aerodaq database (%s); run aerodaq db check",
				    st->path, what, sqlite3_errmsg(st->db));
	case SQLITE_READONLY:
		explain_access(st->path, why, sizeof why);
		return ad_error_set(err, AD_ERR_IO, "%s: nothing written: %s", st->path,
				    why[0] ? why : sqlite3_errmsg(st->db));
	case SQLITE_CANTOPEN:
	case SQLITE_PERM:
		explain_access(st->path, why, sizeof why);
		return ad_error_set(err, AD_ERR_IO, "%s: %s: %s", st->path, what,
				    why[0] ? why : sqlite3_errmsg(st->db));
	case SQLITE_FULL:
		return ad_error_set(err, AD_ERR_IO, "%s: %s: the disk is full", st->path, what);
	case SQLITE_BUSY:
		return ad_error_set(err, AD_ERR_DB,
				    "%s: %s: gave up after %.0f s waiting for another process's "
				    "write (is one stuck?)",
				    st->path, what, st->wait_limit_s);
	default:
		return ad_error_set(err, AD_ERR_DB, "%s: %s: %s", st->path, what,
				    sqlite3_errmsg(st->db));
	}
}

/* ---- waiting for the lock ------------------------------------------ */

/*
 * SQLite's busy handler: called while another connection holds the lock
 * we need. Polls often (an import pauses between batches for longer
 * than the poll), tells the operation once after STORE_WAIT_NOTICE_S,
 * and gives up after the wait limit.
 */
static int store_busy(void *arg, int count)
{
	struct store *st = arg;
	double now = ad_now_s(), waited;

	if (count == 0) {
		st->wait_start_s = now;
		st->wait_noticed = 0;
	}
	waited = now - st->wait_start_s;
	if (waited >= st->wait_limit_s)
		return 0;
	if (!st->wait_noticed && waited >= STORE_WAIT_NOTICE_S && st->wait_err) {
		ad_warn(st->wait_err,
			"%s: waiting for another process to finish writing (up to %.0f s)",
			st->path, st->wait_limit_s);
		st->wait_noticed = 1;
	}
	usleep((useconds_t)(STORE_WAIT_POLL_S * 1e6));
	return 1;
}

/* The wait limit: STORE_WAIT_S, or $AERODAQ_DB_WAIT_S. */
static int wait_limit(double *limit_s, struct ad_error *err)
{
	const char *env = getenv("AERODAQ_DB_WAIT_S");

	*limit_s = STORE_WAIT_S;
	if (!env || !*env)
		return 0;
	if (ad_parse_double(env, limit_s) < 0 || !isfinite(*limit_s) || *limit_s < 0)
		return ad_error_set(err, AD_ERR_ARG,
				    "AERODAQ_DB_WAIT_S: expected a number of seconds >= 0, got '%s'",
				    env);
	return 0;
}

/* ---- transactions ---------------------------------------------------- */

int store_tx_begin(struct store *st, struct ad_error *err)
{
	int rc;

	if (st->tx_depth++ > 0)
		return 0;
	st->tx_failed = 0;
	st->wait_err = err;
	st->wait_noticed = 0;
	rc = sqlite3_exec(st->db, "BEGIN IMMEDIATE", NULL, NULL, NULL);
	st->wait_err = NULL;
	if (rc != SQLITE_OK) {
		st->tx_depth = 0;
		return store_db_fail(st, err, "cannot write");
	}
	if (st->wait_noticed)
		ad_info(err, "%s: free after %.1f s", st->path, ad_now_s() - st->wait_start_s);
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
	if (sqlite3_exec(st->db, "COMMIT", NULL, NULL, NULL) != SQLITE_OK) {
		rc = store_db_fail(st, err, "commit");
		sqlite3_exec(st->db, "ROLLBACK", NULL, NULL, NULL);
		return rc;
	}
	return 0;
}

/* ---- paths ----------------------------------------------------------- */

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
	for (char *p = dir + 1;; p++) {
		if (*p != '/' && *p != '\0')
			continue;
		char c = *p;
		*p = '\0';
		if (mkdir(dir, 0755) != 0 && errno != EEXIST)
			return ad_error_set(err, AD_ERR_IO, "%s: cannot create directory: %s",
					    dir, strerror(errno));
		*p = c;
		if (!c)
			return 0;
	}
}

/* ---- checks before writing ----------------------------------------- */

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

/* A read at open failed: the file's permissions, or a file that is not ours. */
static int open_read_failed(struct store *st, struct ad_error *err)
{
	char why[PATH_MAX * 3 + 256];
	int prim = sqlite3_extended_errcode(st->db) & 0xff;

	explain_access(st->path, why, sizeof why);
	if (why[0] && (prim == SQLITE_READONLY || prim == SQLITE_CANTOPEN || prim == SQLITE_PERM ||
		       prim == SQLITE_IOERR))
		return ad_error_set(err, AD_ERR_IO, "%s: cannot open: %s", st->path, why);
	return ad_error_set(err, AD_ERR_FORMAT,
			    "%s: not an aerodaq database or corrupt (%s); refused, file left untouched",
			    st->path, sqlite3_errmsg(st->db));
}

/*
 * Everything that decides whether we may write, by reading only:
 * application_id, tables of a foreign database, schema version. *version
 * gets the file's version (0: new). Reading here is also what makes
 * SQLite recover a crashed writer's log (store_sqlite_log).
 */
static int check_existing(struct store *st, long long *version, struct ad_error *err)
{
	long long app, tables;

	store_opening = st;
	if (store_query_int(st, "PRAGMA application_id", &app, NULL) < 0 ||
	    store_query_int(st, "PRAGMA user_version", version, NULL) < 0 ||
	    store_query_int(st, "SELECT count(*) FROM sqlite_schema", &tables, NULL) < 0) {
		store_opening = NULL;
		return open_read_failed(st, err);
	}
	store_opening = NULL;
	if (app == 0 && tables == 0 && *version == 0)
		return 0;	/* new */
	if (app != STORE_APPLICATION_ID)
		return ad_error_set(err, AD_ERR_FORMAT,
				    "%s: not an aerodaq database (an SQLite file of another application, "
				    "application_id 0x%llx, %lld schema objects); refused, file left untouched",
				    st->path, app, tables);
	if (*version > STORE_SCHEMA_VERSION)
		return ad_error_set(err, AD_ERR_FORMAT,
				    "%s: schema version %lld is newer than this aerodaq understands (%d); "
				    "use a newer aerodaq. Refused, file left untouched",
				    st->path, *version, STORE_SCHEMA_VERSION);
	if (*version < 1)
		return ad_error_set(err, AD_ERR_FORMAT,
				    "%s: aerodaq database without a schema version; refused, file left untouched",
				    st->path);
	return 0;
}

int store_quick_check(struct store *st, struct ad_error *err)
{
	struct store_stmt *s;
	char res[512] = "";
	int rc = store_prepare(st, "PRAGMA quick_check(1)", &s, err);

	if (rc < 0)
		return rc;
	rc = store_step(st, s, "quick_check", err);
	if (rc == 1)
		store_col_text(s, 0, res, sizeof res);
	store_release(st, s);
	if (rc < 0)
		return rc;
	if (strcmp(res, "ok") != 0)
		return ad_error_set(err, AD_ERR_FORMAT, "%s: corrupt aerodaq database (quick_check: %s)",
				    st->path, res[0] ? res : "no answer");
	return 0;
}

int store_integrity_check(struct store *st, struct ad_error *err)
{
	struct store_stmt *s;
	char res[512] = "";
	int rc = store_prepare(st, "PRAGMA integrity_check(1)", &s, err);

	if (rc < 0)
		return rc;
	rc = store_step(st, s, "integrity_check", err);
	if (rc == 1)
		store_col_text(s, 0, res, sizeof res);
	store_release(st, s);
	if (rc < 0)
		return rc;
	if (strcmp(res, "ok") != 0)
		return ad_error_set(err, AD_ERR_DB, "%s: integrity_check: %s", st->path, res);
	/* Foreign keys too: integrity_check does not look at them. */
	if ((rc = store_prepare(st, "PRAGMA foreign_key_check", &s, err)) < 0)
		return rc;
	rc = store_step(st, s, "foreign_key_check", err);
	if (rc == 1) {
		store_col_text(s, 0, res, sizeof res);
		rc = ad_error_set(err, AD_ERR_DB, "%s: foreign_key_check: a row of %s has no parent",
				  st->path, res);
	}
	store_release(st, s);
	return rc < 0 ? rc : 0;
}

/* ---- migrations ------------------------------------------------------ */

/* The meta rows of a migration to target from version v. */
static int write_meta(struct store *st, long long v, int target, struct ad_error *err)
{
	struct store_stmt *s;
	char sql[256], now[40];
	int rc;

	snprintf(sql, sizeof sql,
		 "PRAGMA user_version = %d;"
		 "INSERT INTO meta VALUES ('schema_version', '%d')"
		 " ON CONFLICT(key) DO UPDATE SET value = excluded.value;",
		 target, target);
	if ((rc = store_exec(st, sql, err)) < 0)
		return rc;
	if ((rc = store_prepare(st, "INSERT INTO meta VALUES (?1, ?2) ON CONFLICT(key)"
				    " DO UPDATE SET value = excluded.value", &s, err)) < 0)
		return rc;
	store_now_utc(now, sizeof now);
	store_bind_text(s, 1, v == 0 ? "created_utc" : "migrated_utc");
	store_bind_text(s, 2, now);
	rc = store_step(st, s, "meta", err);
	store_release(st, s);
	if (rc == 0 && v == 0)
		rc = store_exec(st, "INSERT INTO meta VALUES ('created_by', 'aerodaq " AD_VERSION "')",
				err);
	return rc < 0 ? rc : 0;
}

/* Applies migrations from the file's version up to target, in one transaction. */
static int migrate(struct store *st, int target, struct ad_error *err)
{
	long long v;
	char sql[64];
	int rc;

	if ((rc = store_tx_begin(st, err)) < 0)
		return rc;
	/* Re-read under the write lock: another process may have migrated. */
	rc = store_query_int(st, "PRAGMA user_version", &v, err);
	if (rc == 0 && v > target)
		rc = ad_error_set(err, AD_ERR_DB, "%s: schema version %lld is newer than %d",
				  st->path, v, target);
	/* An old file is checked before the migration writes into it. */
	if (rc == 0 && v > 0 && v < target)
		rc = store_quick_check(st, err);
	/* A new file gets its application_id in the same transaction as its
	 * tables: no other process can ever see one without the other. */
	if (rc == 0 && v == 0) {
		snprintf(sql, sizeof sql, "PRAGMA application_id = %d", STORE_APPLICATION_ID);
		rc = store_exec(st, sql, err);
	}
	for (long long i = v; rc == 0 && i < target; i++)
		rc = store_exec(st, store_migrations[i], err);
	if (rc == 0 && v < target)
		rc = write_meta(st, v, target, err);
	return store_tx_end(st, rc, err);
}

/* ---- opening --------------------------------------------------------- */

/* Opens the connection and sets the per-connection pragmas (no writes). */
static int open_conn(const char *path, struct store **out, struct ad_error *err)
{
	struct store *st = calloc(1, sizeof *st);
	int rc;

	pthread_once(&store_log_once, store_install_log);
	if (!st || !(st->path = ad_strdup(path))) {
		free(st);
		return ad_error_set(err, AD_ERR_NOMEM, "out of memory");
	}
	if ((rc = wait_limit(&st->wait_limit_s, err)) < 0) {
		store_close(st);
		return rc;
	}
	if (sqlite3_open_v2(path, &st->db, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, NULL) !=
	    SQLITE_OK) {
		rc = st->db ? store_db_fail(st, err, "cannot open")
			    : ad_error_set(err, AD_ERR_NOMEM, "%s: out of memory", path);
		store_close(st);
		return rc;
	}
	sqlite3_extended_result_codes(st->db, 1);
	sqlite3_busy_handler(st->db, store_busy, st);
	if ((rc = store_exec(st, "PRAGMA foreign_keys = ON", err)) < 0) {
		store_close(st);
		return rc;
	}
	*out = st;
	return 0;
}

/*
 * A new file is switched to WAL (an exclusive lock). When two processes
 * open a new file at once, SQLite may answer SQLITE_BUSY at once instead
 * of waiting in the busy handler (it refuses a lock upgrade that could
 * deadlock), so the switch is retried here for as long as the wait limit.
 */
static int set_wal(struct store *st, struct ad_error *err)
{
	double deadline = ad_now_s() + st->wait_limit_s;
	char mode[16] = "";
	int rc;

	for (;;) {
		struct store_stmt *s;
		if ((rc = store_prepare(st, "PRAGMA journal_mode = WAL", &s, err)) < 0)
			return rc;
		rc = store_step(st, s, "cannot switch to WAL", NULL);
		if (rc == 1)
			store_col_text(s, 0, mode, sizeof mode);
		store_release(st, s);
		if (rc == 1 || (sqlite3_extended_errcode(st->db) & 0xff) != SQLITE_BUSY ||
		    ad_now_s() >= deadline)
			break;
		usleep(5000);
	}
	if (rc != 1)
		return store_db_fail(st, err, "cannot switch to WAL");
	if (strcasecmp(mode, "wal") != 0)	/* e.g. a network filesystem without shared memory */
		ad_warn(err, "%s: journal mode is %s, not WAL", st->path, mode);
	return 0;
}

/* The file is in WAL mode already (its header says so: no lock needed to switch). */
static int is_wal(struct store *st)
{
	struct store_stmt *s;
	char mode[16] = "";

	if (store_prepare(st, "PRAGMA journal_mode", &s, NULL) < 0)
		return 0;
	if (store_step(st, s, "journal mode", NULL) == 1)
		store_col_text(s, 0, mode, sizeof mode);
	store_release(st, s);
	return strcasecmp(mode, "wal") == 0;
}

/* The path as given, or the default one; a new file's directories. */
static int prepare_path(const char **path, char *defpath, size_t size, struct ad_error *err)
{
	struct stat sb;
	int rc;

	if (!*path || !**path) {
		if ((rc = store_default_path(defpath, size, err)) < 0)
			return rc;
		*path = defpath;
	}
	if (stat(*path, &sb) == 0) {
		if (!S_ISREG(sb.st_mode))
			return ad_error_set(err, AD_ERR_FORMAT, "%s: not a regular file", *path);
		return check_magic(*path, sb.st_size, err);
	}
	if (errno == ENOENT)
		return make_parent_dirs(*path, err);
	return ad_error_set(err, AD_ERR_IO, "%s: %s", *path, strerror(errno));
}

int store_open(const char *path, struct store **out, struct ad_error *err)
{
	char defpath[PATH_MAX];
	struct store *st = NULL;
	long long version = 0;
	int rc;

	*out = NULL;
	if ((rc = prepare_path(&path, defpath, sizeof defpath, err)) < 0)
		return rc;
	if ((rc = open_conn(path, &st, err)) < 0)
		return rc;
	if ((rc = check_existing(st, &version, err)) < 0)
		goto fail;
	/* A crash's leftovers were just recovered: check before anything trusts the file. */
	if (st->recovered && (rc = store_quick_check(st, err)) < 0) {
		ad_error_prefix(err, "after an unclean shutdown");
		goto fail;
	}
	/* From here on we know the file is ours (or new): writing is allowed. */
	if (!is_wal(st) && (rc = set_wal(st, err)) < 0)
		goto fail;
	/* The read-only commands of a current file take no lock at all. */
	if (version < STORE_SCHEMA_VERSION && (rc = migrate(st, STORE_SCHEMA_VERSION, err)) < 0)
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
	for (size_t i = 0; i < STORE_STMT_CACHE; i++) {
		if (st->cache[i].stmt)
			sqlite3_finalize(st->cache[i].stmt);
		free(st->cache[i].sql);
	}
	if (st->db)
		sqlite3_close(st->db);
	free(st->path);
	free(st);
}

const char *store_path(const struct store *st)
{
	return st->path;
}

int store_recovered(const struct store *st)
{
	return st->recovered;
}

int store_schema_version(struct store *st)
{
	long long v = -1;

	if (store_query_int(st, "PRAGMA user_version", &v, NULL) < 0)
		return -1;
	return (int)v;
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
		rc = store_exec(st, sql, err);
	store_close(st);
	return rc;
}

/* ---- SHA-256 --------------------------------------------------------- */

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
	for (int i = 0; i < SHA256_DIGEST_SIZE; i++)
		snprintf(hex + 2 * i, 3, "%02x", d[i]);
	return 0;
}
