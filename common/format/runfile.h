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

/*
 * Creates path for writing; nothing is written yet. The file is created
 * under its final name with O_EXCL | O_NOFOLLOW (never an existing file,
 * never through a symlink; runfile.c says why not a temporary file);
 * overwrite removes an existing file or link first.
 */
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

/* ---- channel metadata -------------------------------------------------- */

/*
 * One recorded channel as the run file describes it: every
 * "# channel.NAME.KEY: value" line, typed. One key table
 * (common/format/runfile_meta.c) gives each key its type, bounds and
 * place in this struct; the writer (runfile_write_channel) writes from
 * it, the reader (table_read) fills it and refuses a value out of bounds
 * where it reads it, so a key written is a key read (docs/runfile.md,
 * "Channel metadata").
 */
#define RUNFILE_MAX_CHANNELS 64
#define RUNFILE_CAL_MAX 6	/* calibration c0 .. c5 (the rig's RIG_MAX_POLY) */
#define RUNFILE_CONV_MAX 4	/* the device's raw -> range-unit polynomial, order <= 3 */

/* Bits of runfile_channel.have: which keys the file has (or the writer writes). */
enum runfile_channel_have {
	RUNFILE_HAVE_QUANTITY = 1u << 0,
	RUNFILE_HAVE_UNIT = 1u << 1,
	RUNFILE_HAVE_COLUMN = 1u << 2,
	RUNFILE_HAVE_RAW_COLUMN = 1u << 3,
	RUNFILE_HAVE_SUBDEVICE = 1u << 4,
	RUNFILE_HAVE_CHANNEL = 1u << 5,
	RUNFILE_HAVE_RANGE = 1u << 6,
	RUNFILE_HAVE_AREF = 1u << 7,
	RUNFILE_HAVE_MAXDATA = 1u << 8,
	RUNFILE_HAVE_RANGE_MIN = 1u << 9,
	RUNFILE_HAVE_RANGE_MAX = 1u << 10,
	RUNFILE_HAVE_RANGE_UNIT = 1u << 11,
	RUNFILE_HAVE_CONVERSION_ORDER = 1u << 12,
	RUNFILE_HAVE_CONVERSION_ORIGIN = 1u << 13,
	RUNFILE_HAVE_CONVERSION_COEF = 1u << 14,
	RUNFILE_HAVE_CONV_SOURCE = 1u << 15,
	RUNFILE_HAVE_CALIBRATION = 1u << 16,
	RUNFILE_HAVE_CAL_DATE = 1u << 17,
	RUNFILE_HAVE_CAL_UNCERTAINTY = 1u << 18,
	RUNFILE_HAVE_ROLE = 1u << 19,
	RUNFILE_HAVE_PRESSURE_REFERENCE = 1u << 20,
	/* groups, as the acquisition writes them */
	RUNFILE_HAVE_WIRING = RUNFILE_HAVE_SUBDEVICE | RUNFILE_HAVE_CHANNEL |
			      RUNFILE_HAVE_RANGE | RUNFILE_HAVE_AREF,
	RUNFILE_HAVE_DEVICE = RUNFILE_HAVE_MAXDATA | RUNFILE_HAVE_RANGE_MIN |
			      RUNFILE_HAVE_RANGE_MAX | RUNFILE_HAVE_RANGE_UNIT |
			      RUNFILE_HAVE_CONVERSION_ORDER | RUNFILE_HAVE_CONVERSION_ORIGIN |
			      RUNFILE_HAVE_CONVERSION_COEF | RUNFILE_HAVE_CONV_SOURCE,
};

struct runfile_channel {
	char name[32];		/* NAME: letters, digits, '_', '-' (no '.', ':', blanks, '#') */
	unsigned have;		/* enum runfile_channel_have bits */
	char quantity[32];	/* force, pressure, angle, temperature, voltage, ... */
	char unit[16];		/* of the value column: N, Pa, deg, ... */
	char column[64];	/* the value column, "thrust_n" */
	char raw_column[64];	/* the raw-count column, "thrust_raw" */
	int subdevice, channel, range;	/* the wiring (the rig file's) */
	char aref[8];		/* ground, common, diff, other */
	uint32_t maxdata;	/* raw counts run 0 .. maxdata */
	double range_min, range_max;	/* the device range, in range_unit */
	char range_unit[16];
	unsigned conversion_order;	/* v = sum_i coef_i (raw - origin)^i */
	double conversion_origin;
	size_t n_conversion_coef;
	double conversion_coef[RUNFILE_CONV_MAX];
	char conv_source[16];	/* linear, softcal, hardcal */
	size_t n_calibration;	/* value = sum_i c_i v^i, v in range units */
	double calibration[RUNFILE_CAL_MAX];
	char cal_date[32];
	double cal_uncertainty;	/* standard uncertainty of the slope, unit per range unit */
	char role[16];		/* what the analysis takes it for: none, chamber */
	char pressure_reference[16];	/* a pressure transducer's: gauge, absolute */
};

/*
 * Writes the "# channel.NAME.KEY: value" lines of every key in ch->have
 * (docs/runfile.md order); numbers with the fewest digits (15 to 17) that
 * read back as exactly the same double. Only before runfile_begin_data.
 * A value its reader would refuse is refused here (AD_ERR_ARG naming the
 * key), before anything of the channel is written.
 */
int runfile_write_channel(struct runfile_writer *w, const struct runfile_channel *ch,
			  struct ad_error *err);

/*
 * Checks a metadata value against the key table: for the keys the table
 * knows (rate_hz, scans, trigger_time_s, ..., channel.NAME.KEY) the type
 * and bounds; other keys pass. Returns 0, or AD_ERR_RANGE with the reason
 * (without file or line) in why. runfile_meta and the reader both call it.
 */
int runfile_meta_check(const char *key, const char *value, char *why, size_t why_size);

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
	/* run files: the metadata the key table types, validated as read */
	double rate_hz;		/* rate_hz, 0 when absent */
	size_t n_channels;	/* the channels, in the order their keys first appear */
	struct runfile_channel *channels;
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
	/*
	 * Bound on the input's size (0: none for a regular file,
	 * AD_INFILE_STREAM_MAX for a pipe or device, common/infile.h).
	 */
	size_t max_bytes;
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
/* The run's free text: "notes" (or, in files of older versions, "note"), or NULL. */
const char *runfile_notes(const struct ad_table *t);
/* The channel named name, or NULL. */
const struct runfile_channel *runfile_channel_named(const struct ad_table *t, const char *name);
/* The first channel of quantity q ("force"), or NULL. */
const struct runfile_channel *runfile_channel_of_quantity(const struct ad_table *t,
							  const char *quantity);
/* The channel whose value column is column (exact name), or NULL. */
const struct runfile_channel *runfile_channel_of_column(const struct ad_table *t,
							const char *column);
/* Column index of a name or a 1-based index string; -1 if none. */
int table_column(const struct ad_table *t, const char *name_or_index);
/* 1-based line number in the file of data row `row` (0-based), for messages. */
size_t table_row_line(const struct ad_table *t, size_t row);

#endif
