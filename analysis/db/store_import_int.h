/*
 * store_import_int.h - between store_import.c (the plan: batches,
 * resuming, counting) and the readers of each file kind
 * (store_import_tcdb.c, store_import_motor.c, store_import_records.c).
 * A reader turns the whole file into a plan of records, checked, before
 * anything is written. Not for other modules.
 */
#ifndef AN_STORE_IMPORT_INT_H
#define AN_STORE_IMPORT_INT_H

#include "analysis/db/store_import.h"
#include "analysis/db/store_records_int.h"
#include "common/format/motor.h"

enum import_item_kind { ITEM_MOTOR, ITEM_VEHICLE, ITEM_FLIGHT };

/* One record read from the file, waiting to be written. */
struct import_item {
	enum import_item_kind kind;
	size_t line;			/* where it starts in the file */
	union {
		struct {
			struct store_motor m;
			struct motor_curve curve;	/* n == 0: no curve */
		} motor;
		struct store_vehicle v;
		struct store_flight f;	/* f.vehicle_name names its vehicle */
	} u;
};

struct import_plan {
	const char *path;
	const char *format;		/* curve format: "RASP", "RockSim", "thrustcurve-db" */
	struct import_item *items;
	size_t n, cap;
	size_t curves_refused;
};

/* A new zeroed item of a kind at the end of the plan (NULL: out of memory). */
struct import_item *import_plan_add(struct import_plan *p, enum import_item_kind kind,
				    size_t line);
void import_plan_free(struct import_plan *p);

/* "\xEF\xBB\xBF", the UTF-8 byte order mark some editors write first. */
#define IMPORT_UTF8_BOM "\xEF\xBB\xBF"

/* The readers: the whole file into p, or AD_ERR_FORMAT "PATH:LINE: ..." and p empty. */
int import_read_tcdb(const char *path, struct import_plan *p, struct ad_error *err);
int import_read_motor_file(const char *path, int rse, const char *source,
			   struct import_plan *p, struct ad_error *err);
int import_read_records(const char *path, struct import_plan *p, struct ad_error *err);

/*
 * The motor record of a motor file's curve (header fields, names mapped,
 * class from the curve), moved into a plan item with its curve; refuses
 * what the readers refuse ("PATH:LINE: motor 'X': ...").
 */
int import_motor_item(struct import_plan *p, struct motor_curve *curve, const char *source,
		      size_t line, struct ad_error *err);

#endif
