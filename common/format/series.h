/*
 * series.h - one time series (time + one value column) out of a run file
 * or a foreign file, in SI units: what `aerodaq thrust` (force) and
 * `aerodaq damping` (angle) analyse.
 *
 * Column choice, in order: the option (name or 1-based index); in a run
 * file the first channel whose quantity matches; in a foreign file a
 * header name with a unit suffix (time_s, time_ms, thrust_n, force_lbf,
 * thrust_kgf, angle_deg, angle_rad ...) or a logger's unit word as the
 * whole header (millis, micros, grams, kg, lbs, lbf, N). Units come from
 * the option, else from the run-file channel metadata or the header,
 * through the unit table (common/units.h); a headerless file needs both
 * units given (the error says which option). Times must strictly
 * increase (the error names the line).
 */
#ifndef DAQ_SERIES_H
#define DAQ_SERIES_H

#include <stddef.h>

#include "common/err.h"
#include "common/format/runfile.h"

struct series_opts {
	const char *time_col;	/* NULL: auto */
	const char *value_col;	/* NULL: auto */
	const char *quantity;	/* "force" or "angle": which channel to pick */
	const char *time_unit;	/* NULL: auto; "s", "ms", "us" */
	/*
	 * NULL: auto. Any unit of common/units.h for the quantity: force N kN
	 * lbf kgf gf ... or a mass unit read as a weight (g, kg, lb: a load
	 * cell logged in "grams"); angle deg rad.
	 */
	const char *value_unit;
	/*
	 * Further columns to load into table as they are in the file (names or
	 * 1-based indexes; one that does not exist is skipped, its cols[] entry
	 * stays NULL): e.g. a firing's chamber pressure beside its thrust,
	 * without a second read of the file.
	 */
	const char *const *extra_columns;
	size_t n_extra_columns;
};

/*
 * t_s and v are the table's time and value columns, converted in place to
 * SI (no copy: a 1 M-row file is loaded in one pass); series_free frees
 * them with the table (its metadata and run-file channels stay readable).
 */
struct series {
	size_t n;
	double *t_s;		/* seconds; == table->cols[time column] */
	double *v;		/* SI: N for force, rad for angle; == table->cols[value column] */
	double rate_hz;		/* run-file rate_hz, else 1 / median dt */
	char value_column[64];	/* the column used */
	struct ad_table *table;	/* the whole table (metadata, other columns) */
};

int series_load(const char *path, const struct series_opts *o, struct series *out,
		struct ad_error *err);
void series_free(struct series *s);

#endif
