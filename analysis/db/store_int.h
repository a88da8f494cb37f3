/*
 * store_int.h - private to the store module (store.c, store_import.c,
 * store_record.c): transactions that nest, and the find-or-add of a
 * motor with a curve that the importers share. Not for other modules.
 */
#ifndef AN_STORE_INT_H
#define AN_STORE_INT_H

#include "analysis/db/store.h"

struct sqlite3;

/* The connection, for the store's own files beside store.c (store_chamber.c). */
struct sqlite3 *store_sqlite(struct store *st);
/* Migration 4's SQL: the propellants and static_test_chambers tables (store_chamber.c). */
extern const char store_chamber_schema_sql[];

/*
 * Transactions nest by counting: the outermost begin is BEGIN IMMEDIATE
 * (a writer takes the lock at once, so two writers queue on the busy
 * timeout instead of failing on a read-to-write upgrade); only the
 * outermost end commits. store_tx_end(st, rc) with rc != 0 marks the
 * whole transaction failed; the outermost end then rolls back. Returns
 * rc, or the COMMIT failure.
 */
int store_tx_begin(struct store *st, struct ad_error *err);
int store_tx_end(struct store *st, int rc, struct ad_error *err);

/* An import file already recorded by its SHA-256? *id 0 if not. */
int store_import_file_find(struct store *st, const char *sha256, int64_t *id,
			   struct ad_error *err);
int store_import_file_add(struct store *st, const char *path, const char *sha256,
			  const char *kind, int64_t *id, struct ad_error *err);

/*
 * Finds the motor with m's identity (manufacturer + designation +
 * source, case-insensitive) or adds it, then adds the curve c (may be
 * NULL) unless the motor already has a curve with the same points.
 * Counters in res are incremented. *motor_id (may be NULL) gets the id.
 */
int store_put_motor(struct store *st, const struct store_motor *m,
		    const struct motor_curve *c, const char *format,
		    const char *file_path, const char *file_sha256,
		    int64_t import_file_id, struct store_import_result *res,
		    int64_t *motor_id, int64_t *curve_id, struct ad_error *err);

/* Records the import file of a vehicle or flight ("vehicles" / "flights"). */
int store_set_import_file(struct store *st, const char *table, int64_t id, int64_t file_id,
			  struct ad_error *err);

/* Links flights whose motor is known only by name, where it now resolves. */
int store_link_flights(struct store *st, size_t *linked, struct ad_error *err);

/* Same flight already stored (vehicle, date, motor name, apogee)? */
int store_flight_exists(struct store *st, const struct store_flight *f, int *exists,
			struct ad_error *err);

/* Parsers of store_import.c, called by store_import() inside its transaction. */
int store_import_tcdb(struct store *st, const char *path, const char *sha256,
		      int64_t file_id, struct store_import_result *res,
		      struct ad_error *err);
int store_import_records(struct store *st, const char *path, int64_t file_id,
			 struct store_import_result *res, struct ad_error *err);
int store_import_motor_file(struct store *st, const char *path, const char *sha256,
			    int64_t file_id, int rse, struct store_import_result *res,
			    struct ad_error *err);

/* Source for motors from .eng / .rse files (store_set_import_source). */
const char *store_import_source(const struct store *st);

/* Canonical full name of a manufacturer abbreviation used in .eng files ("AT"). */
const char *store_manufacturer_alias(const char *abbrev);
/* The .eng abbreviation of a full name ("AeroTech" -> "AT"), or NULL. */
const char *store_manufacturer_abbrev(const char *full);
/* Common name ("I65") from a designation ("HP-I65W"); "" if none. */
void store_common_name(const char *designation, char *out, size_t size);

#endif
