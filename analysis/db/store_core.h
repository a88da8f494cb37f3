/*
 * store_core.h - the core of the motor and vehicle database: one SQLite
 * file (docs/schema.md), opened, checked, migrated and written in
 * transactions. The records (store_records.h) and the importers
 * (store_import.h) sit above this; nothing here knows about them.
 *
 * A `struct store` is one connection (foreign keys on, WAL). A writer
 * that finds the database locked by another process waits for it (an
 * import commits in batches, so the wait is short), says so through the
 * log sink of the operation's error object after STORE_WAIT_NOTICE_S,
 * and gives up only after the wait limit (STORE_WAIT_S, or
 * $AERODAQ_DB_WAIT_S seconds).
 *
 * Integrity is checked where the file can have been damaged, not on
 * every open: store_open runs PRAGMA quick_check when it finds that the
 * last process to write the file did not close it (SQLite recovered a
 * write-ahead log it left behind) and before migrating an older schema;
 * the importers run it before they write; `db check` runs the full
 * store_integrity_check.
 */
#ifndef AN_STORE_CORE_H
#define AN_STORE_CORE_H

#include <stddef.h>
#include <stdint.h>

#include "common/err.h"

/* Current schema version (PRAGMA user_version and meta.schema_version). */
#define STORE_SCHEMA_VERSION 5
/* PRAGMA application_id of an aerodaq database: "ADAQ" in ASCII. */
#define STORE_APPLICATION_ID 0x41444151

/*
 * How long a writer waits for another process's transaction, s. An
 * import holds the lock for one bounded batch at a time (well under a
 * second, docs/schema.md), so a wait this long means a process that is
 * stuck, not one that is busy. $AERODAQ_DB_WAIT_S overrides it.
 */
#define STORE_WAIT_S 600.0
/* After this long waiting, the operation's log sink is told (a warning). */
#define STORE_WAIT_NOTICE_S 1.0

struct store; /* opaque: one open connection */

/*
 * The database path a command uses when --db is not given: $AERODAQ_DB,
 * else $XDG_DATA_HOME/aerodaq/aerodaq.db, else
 * $HOME/.local/share/aerodaq/aerodaq.db. Writes it into buf.
 */
int store_default_path(char *buf, size_t size, struct ad_error *err);

/*
 * Opens path (NULL: store_default_path()), creating the file and its
 * directories on first use, and migrates an older schema forward in one
 * transaction. Refused without writing a byte (AD_ERR_FORMAT, the message
 * says why and "file left untouched"): a file that is not an SQLite
 * database, an SQLite database of another application, an aerodaq
 * database that fails quick_check where one is run (above), one with a
 * newer schema than STORE_SCHEMA_VERSION. A zero-length file counts as
 * new. A file or directory the user may not write is AD_ERR_IO with a
 * message that says so.
 */
int store_open(const char *path, struct store **out, struct ad_error *err);
void store_close(struct store *st);
/* Path of the open file (owned by st). */
const char *store_path(const struct store *st);
/* Schema version of the open file (PRAGMA user_version), after migration. */
int store_schema_version(struct store *st);
/*
 * 1 when store_open found the file as a crash leaves it (a write-ahead
 * log recovered) and therefore checked it with quick_check.
 */
int store_recovered(const struct store *st);

/* PRAGMA quick_check: 0 when "ok", else AD_ERR_FORMAT naming the first problem. */
int store_quick_check(struct store *st, struct ad_error *err);
/*
 * PRAGMA integrity_check and foreign_key_check: 0 when both are clean,
 * else AD_ERR_DB with the first problem.
 */
int store_integrity_check(struct store *st, struct ad_error *err);

/* SHA-256 of a file as 64 lowercase hex digits (nettle). */
int store_sha256_file(const char *path, char hex[65], struct ad_error *err);

/*
 * For tests of migrations: creates path with the schema exactly as it
 * was at version (1 .. STORE_SCHEMA_VERSION), then runs sql (may be
 * NULL: e.g. INSERTs of that version's rows, or a PRAGMA user_version to
 * fake a newer file). Never used by the commands.
 */
int store_create_at_version(const char *path, int version, const char *sql,
			    struct ad_error *err);

#endif
