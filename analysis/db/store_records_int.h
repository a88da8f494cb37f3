/*
 * store_records_int.h - what the record files of analysis/db/ share with
 * each other and with the importers above them: the table of each record
 * type, the find-or-add of a motor with a curve, the import-file records,
 * the checks of names, dates and numbers, and manufacturer names. Not
 * for other modules.
 */
#ifndef AN_STORE_RECORDS_INT_H
#define AN_STORE_RECORDS_INT_H

#include "analysis/db/store_records.h"
#include "analysis/db/store_sql.h"

struct motor_curve;

/* The rows of each record type (store_motor.c, store_vehicle.c, store_test.c). */
extern const struct store_table store_motor_table, store_curve_table, store_vehicle_table,
	store_flight_table, store_test_table, store_balance_table, store_import_file_table;

/* ---- checks (store_fields.c) ---------------------------------------- */

/*
 * A name a record may have: not empty, no control characters, valid
 * UTF-8, not beginning with '#' (ids are written #ID). what names the
 * field in the message ("vehicle name"). AD_ERR_ARG.
 */
int store_name_check(const char *what, const char *name, struct ad_error *err);
/* The n bytes at s are UTF-8 (RFC 3629). */
int store_utf8_valid(const char *s, size_t n);
/* An ISO 8601 date as precise as known: YYYY, YYYY-MM, YYYY-MM-DD, with an optional time. */
int store_date_check(const char *date, struct ad_error *err);
/*
 * Everything a record of a kind must satisfy before it is written: its
 * names, every number of its field table within that field's bounds,
 * and the rules between fields (propellant mass <= total mass, a flight's
 * date). AD_ERR_ARG / AD_ERR_RANGE naming the field.
 */
int store_record_validate(enum store_record_kind kind, const void *rec, struct ad_error *err);

/* Canonical full name of a manufacturer abbreviation used in .eng files ("AT"). */
const char *store_manufacturer_alias(const char *abbrev);
/* The .eng abbreviation of a full name ("AeroTech" -> "AT"), or NULL. */
const char *store_manufacturer_abbrev(const char *full);
/* Common name ("I65") from a designation ("HP-I65W"); "" if none. */
void store_common_name(const char *designation, char *out, size_t size);
/* The impulse class of a common name ("I65" -> "I", "1/2A3" -> "1/2A"); "" if none. */
void store_class_of_common_name(const char *common, char *out, size_t size);
/* Motor sources: measured, cert, mfr, user. */
int store_source_check(const char *source, struct ad_error *err);

/* ---- motors and curves (store_motor.c) ------------------------------ */

/* Counters an import reports (store_import.h's result keeps them). */
struct store_put_counts {
	size_t motors_added, motors_existing, curves_added, curves_existing;
};

/*
 * Finds the motor with m's identity (manufacturer + designation,
 * case-insensitive) or adds it, then adds the curve c (may be NULL)
 * unless the motor already has a curve with the same points. *motor_id
 * and *curve_id (may be NULL) get the ids; counts (may be NULL) are
 * incremented.
 */
int store_put_motor(struct store *st, const struct store_motor *m,
		    const struct motor_curve *c, const char *format,
		    const char *file_path, const char *file_sha256,
		    int64_t import_file_id, struct store_put_counts *counts,
		    int64_t *motor_id, int64_t *curve_id, struct ad_error *err);
/* Fills the computed members of a curve record from its points (analysis/curve.h). */
int store_curve_numbers(const struct motor_curve *c, struct store_curve *out,
			struct ad_error *err);

/* ---- vehicles and flights (store_vehicle.c) ------------------------- */

/* Same flight already stored (vehicle, date, motor name, apogee)? */
int store_flight_exists(struct store *st, const struct store_flight *f, int *exists,
			struct ad_error *err);
/* Links flights whose motor is known only by name, where it now resolves. */
int store_link_flights(struct store *st, size_t *linked, struct ad_error *err);
/* Records the import file of a vehicle or a flight. */
int store_set_import_file(struct store *st, enum store_record_kind kind, int64_t id,
			  int64_t file_id, struct ad_error *err);

/* ---- import files (store_records.c) --------------------------------- */

struct store_import_file {
	int64_t id;
	char path[256];
	char sha256[65];
	char kind[32];
	char imported_utc[32];
	int64_t complete;	/* 0 while its import runs or after it was interrupted */
};

/* The import file with that SHA-256: 1 found (into out), 0 none, < 0 error. */
int store_import_file_find(struct store *st, const char *sha256, struct store_import_file *out,
			   struct ad_error *err);
/* Records an import file as begun (complete 0); *id gets its id. */
int store_import_file_begin(struct store *st, const char *path, const char *sha256,
			    const char *kind, int64_t *id, struct ad_error *err);
/* Marks it complete. */
int store_import_file_done(struct store *st, int64_t id, struct ad_error *err);

#endif
