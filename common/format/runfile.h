/*
 * runfile.h - the run-file format every acquisition writes and every
 * analysis reads (docs/runfile.md is the normative description):
 *
 *   # aerodaq-run: 1
 *   # rig_name: 50 kgf model-motor stand
 *   # device: sim:stand?motor=...
 *   # start_utc: 2026-12-12T05:30:00.123Z
 *   # rate_hz: 10000
 *   # channel.thrust.unit: N
 *   # ...                        (key: value metadata, one per line)
 *   time_s,thrust_n,thrust_raw   (header: column names with units)
 *   -1.0000,0.0123,32771         (one row per scan)
 *   ...
 *   # status: complete            (trailer; absent if the writer died)
 *
 * The writer flushes and fsyncs at least once a second, so a SIGKILL
 * leaves every row written before the last sync; the reader skips a
 * truncated last line with a warning.
 *
 * The reader also takes foreign files (CSV, TSV, whitespace-separated,
 * header optional) from other stands: see struct table_read_opts.
 */
#ifndef DAQ_RUNFILE_H
#define DAQ_RUNFILE_H

#include <stddef.h>
#include <stdint.h>

#include "common/err.h"

#define RUNFILE_FORMAT_VERSION 1

/* ---- writer ---------------------------------------------------------- */

struct runfile_writer;	/* opaque */

struct runfile_column {
	const char *name;	/* "time_s", "thrust_n", "thrust_raw" */
	/*
	 * Digits after the decimal point (fixed notation, never exponent);
	 * -1 writes an integer (raw counts). Choose enough to resolve one LSB
	 * of the channel (runfile_decimals_for()).
	 */
	int decimals;
};

/* Creates path (O_EXCL unless overwrite) for writing; nothing is written yet. */
int runfile_create(const char *path, int overwrite, struct runfile_writer **out,
		   struct ad_error *err);
/* Adds a "# key: value" metadata line; only before runfile_begin_data. */
int runfile_meta(struct runfile_writer *w, const char *key, const char *fmt, ...)
	__attribute__((format(printf, 3, 4)));
/* Writes the column header; rows follow. cols is copied. */
int runfile_begin_data(struct runfile_writer *w, size_t n_cols,
		       const struct runfile_column *cols, struct ad_error *err);
/*
 * Appends n_rows rows of n_cols values (row-major). Syncs to disk when
 * at least one second has passed since the last sync.
 */
int runfile_write_rows(struct runfile_writer *w, const double *values,
		       size_t n_rows, struct ad_error *err);
/* Flushes and fsyncs now. */
int runfile_sync(struct runfile_writer *w, struct ad_error *err);
/*
 * Writes the trailer "# status: complete" (or "incomplete" with a reason,
 * e.g. "overrun at t=12.345 s"), plus "# scans: N", syncs and closes.
 * w is freed even on error.
 */
int runfile_finish(struct runfile_writer *w, int complete, const char *reason,
		   struct ad_error *err);
/* Closes without a trailer (the file then reads as interrupted). */
void runfile_abort(struct runfile_writer *w);
/* Decimal digits so that one step of size lsb is resolved (at least 1). */
int runfile_decimals_for(double lsb);

/* ---- reader ---------------------------------------------------------- */

/* A table of double columns read from a run file or a foreign file. */
struct ad_table {
	char *path;
	int is_runfile;		/* first line was "# aerodaq-run: N" */
	int complete;		/* run file with "# status: complete" trailer */
	size_t n_rows, n_cols;
	char **col_names;	/* header names, or "col1".. when no header */
	double **cols;		/* cols[c][r]; NULL for columns not loaded */
	size_t n_meta;
	char **meta_keys;	/* from "# key: value" lines, in file order */
	char **meta_values;
	size_t first_data_line;	/* 1-based line number of row 0, for messages */
	int has_header;		/* the file had a header line (else names are "colN") */
	/* private to the reader: rows whose line is not first_data_line + row */
	size_t n_jumps;
	size_t *jump_row, *jump_line;
};

struct table_read_opts {
	/*
	 * Only these columns (names, or 1-based indexes as "2") are parsed;
	 * NULL/0: all. Skipping unneeded columns keeps 1 M-row files fast.
	 */
	const char *const *columns;
	size_t n_columns;
	/* 0: auto-detect ',' '\t' ';' or whitespace; else that character. */
	char delimiter;
	/*
	 * Optional, instead of columns: called once the header and the leading
	 * metadata are known, before any row is parsed, to choose the columns
	 * by looking at them (series_load does). want has t->n_cols entries,
	 * all 0 on entry; set want[c] = 1 to load column c. A non-zero return
	 * aborts the read with that code (the callback fills err).
	 */
	int (*select)(const struct ad_table *t, unsigned char *want, void *user,
		      struct ad_error *err);
	void *select_user;
};

/*
 * Reads path. Malformed content fails with AD_ERR_FORMAT and a message
 * "PATH:LINE: expected ..., got '...'"; a truncated last line (no
 * newline, wrong field count) is dropped with a warning through ad_warn.
 */
int table_read(const char *path, const struct table_read_opts *opts,
	       struct ad_table **out, struct ad_error *err);
void table_free(struct ad_table *t);
/* Value of metadata key, or NULL. */
const char *table_meta(const struct ad_table *t, const char *key);
/* Column index of a name or a 1-based index string; -1 if none. */
int table_column(const struct ad_table *t, const char *name_or_index);
/* 1-based line number in the file of data row `row` (0-based), for messages. */
size_t table_row_line(const struct ad_table *t, size_t row);

#endif
