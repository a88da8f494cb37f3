/*
 * series.h - one time series (time + one value column) out of a run file
 * or a foreign file, in SI units: what `aerodaq thrust` (force) and
 * `aerodaq damping` (angle) analyse.
 *
 * Column choice, in order: the option (name or 1-based index); in a run
 * file the first channel whose quantity matches; in a foreign file a
 * header name with a unit suffix (time_s, time_ms, thrust_n, force_lbf,
 * thrust_kgf, angle_deg, angle_rad ...). Units come from the option, else
 * from the run-file metadata or the suffix; a headerless file needs both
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
	const char *value_unit;	/* NULL: auto; force N kN lbf kgf gf; angle deg rad */
	/*
	 * Further columns to load into table as they are in the file (names or
	 * 1-based indexes; one that does not exist is skipped, its cols[] entry
	 * stays NULL): e.g. the pitot and temperature columns of a balance run,
	 * without a second read of the file.
	 */
	const char *const *extra_columns;
	size_t n_extra_columns;
};

/*
 * t_s and v are the table's time and value columns, converted in place to
 * SI (no copy: a 1 M-row file is loaded in one pass); series_free frees
 * them with the table. Every other loaded column of table holds the file's
 * numbers as they were.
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
