/*
 * store_import.h - files into and out of the database: `db import` of
 * RASP .eng, RockSim .rse, the thrustcurve-db JSON and aerodaq records
 * files (INI, docs/database.md), and `db export` of a stored curve. Above
 * the records (store_records.h); the same rules as the readers of
 * common/format/motor.h apply to what is imported and exported.
 */
#ifndef AN_STORE_IMPORT_H
#define AN_STORE_IMPORT_H

#include <stddef.h>
#include <stdint.h>

#include "analysis/db/store_records.h"
#include "common/err.h"

/*
 * Rows (records and thrust points) an import writes per transaction. A
 * batch of this size commits in well under a second, so a writer that
 * waits for an import waits that long, not for the whole file; one curve
 * is never split.
 */
#define STORE_IMPORT_BATCH_ROWS 20000
/* Pause between batches, s: longer than a waiting writer's poll (store_core.c). */
#define STORE_IMPORT_PAUSE_S 0.01

struct store_import_options {
	const char *source;	/* .eng / .rse: "cert", "mfr", "user"; NULL: "user" */
};

struct store_import_result {
	size_t motors_added, curves_added, motors_skipped, curves_skipped;
	size_t vehicles_added, flights_added, flights_linked;
	size_t curves_refused;	/* thrustcurve-db curves a reader would refuse (each warned) */
	size_t batches;		/* transactions committed */
	int already_imported;	/* the same file (SHA-256) was imported before */
	int resumed;		/* an interrupted import of the same file was completed */
	char kind[32];		/* "RASP", "RockSim", "thrustcurve-db", "aerodaq-records" */
};

/*
 * Imports one file: RASP .eng, RockSim .rse (every motor in the file),
 * the thrustcurve-db JSON array, or an aerodaq records file. The whole
 * file is read and checked first, so a malformed file adds nothing and
 * fails with "PATH:LINE: ..." (AD_ERR_FORMAT); then the database is
 * checked (quick_check) and the records are written in transactions of
 * STORE_IMPORT_BATCH_ROWS rows. The import counts as done only with its
 * last batch: interrupted (a kill, a full disk), it leaves whole batches
 * and importing the same file again completes it. Re-importing a
 * complete file adds nothing (file SHA-256, then motor identity:
 * manufacturer + designation, and curve identity: SHA-256 of the
 * points; a file's curve of a motor already stored becomes another
 * curve of that motor). A thrustcurve-db curve that the .eng reader
 * would refuse (negative thrust, times not increasing, fewer than two
 * points, no thrust) is left out with a warning naming the motor; the
 * motor is imported. Flights whose motor was known only by name are
 * linked if the name now resolves. opt and res may be NULL.
 */
int store_import(struct store *st, const char *path, const struct store_import_options *opt,
		 struct store_import_result *res, struct ad_error *err);

enum store_export_format { STORE_EXPORT_ENG, STORE_EXPORT_RSE };

/*
 * Writes curve curve_id (0: the first) of motor motor_id to path as .eng
 * or .rse, through a temporary file in path's directory renamed over
 * path, and only after the format's own reader has read the temporary
 * file back to the same motor and points: what the reader would refuse
 * or read differently (a name holding ';', a curve the format cannot
 * hold) is refused (AD_ERR_FORMAT / AD_ERR_ARG naming why), and path is
 * left as it was.
 */
int store_export(struct store *st, int64_t motor_id, int64_t curve_id,
		 enum store_export_format format, const char *path, struct ad_error *err);

#endif
