/*
 * cmd_acq.h - what the two acquisition commands (`aerodaq fire`,
 * `aerodaq swing`) share around acq_run(): the Ctrl-C handling, the
 * summary they end with and their exit status (STYLE.md §8: shared
 * command code in one small file).
 */
#ifndef DAQ_CMD_ACQ_H
#define DAQ_CMD_ACQ_H

#include "common/err.h"
#include "daq/acquire.h"

/* What `fire` and `swing` both take from the command line. */
struct acq_cli {
	const char *rig_path, *out_path, *device, *note;
	double duration_s;
	int overwrite, quiet;
};

/*
 * Their option rows (cli_opt.h) for a struct T holding a struct acq_cli
 * named acq: output, force, device, duration, note, quiet (--rig differs).
 */
#define ACQ_CLI_OPTS(T)                                                                         \
	{ .name = "output", .short_name = 'o', .type = CLI_STRING,                              \
	  .off = offsetof(T, acq.out_path), .arg = "RUN", .flags = CLI_REQUIRED,                \
	  .help = "run file to write (an existing one only with --force)" },                    \
	{ .name = "force", .short_name = 'f', .type = CLI_FLAG, .off = offsetof(T, acq.overwrite), \
	  .help = "overwrite RUN if it exists", .alias = { { "overwrite", .synonym = 1 } } },    \
	{ .name = "device", .short_name = 'd', .type = CLI_STRING, .off = offsetof(T, acq.device), \
	  .arg = "URI", .help = "use this device instead of the rig's [rig] device" },          \
	{ .name = "duration-s", .short_name = 'D', .type = CLI_NUMBER, .unit = "s", .min = 1e-3,   \
	  .max = 86400 * 7, .off = offsetof(T, acq.duration_s), .arg = "S",                     \
	  .help = "stop after S seconds (instead of the rig's max_duration_s)",                 \
	  .alias = { { "duration" } } },                                                        \
	{ .name = "note", .short_name = 'n', .type = CLI_STRING, .off = offsetof(T, acq.note),     \
	  .arg = "TEXT", .help = "a note written into the run file" },                          \
	{ .name = "quiet", .short_name = 'q', .type = CLI_FLAG, .off = offsetof(T, acq.quiet),     \
	  .help = "no live display or log lines, only the summary" }

/* The acquisition's options from them (and the rig), the status every 0.1 s. */
void acq_cli_options(const struct acq_cli *c, struct rig *rig, struct acq_options *o);

/*
 * SIGINT and SIGTERM ask the loop to stop (the first Ctrl-C keeps the
 * data, a second cancels: acquire.h). No SA_RESTART, so a blocked read
 * returns at once. _restore puts the default handlers back.
 */
void acq_cli_signals_install(void);
void acq_cli_signals_restore(void);

/*
 * After acq_run: a run that recorded nothing (a setup error, which names
 * the rig key to fix) is said here; returns its exit status, 2 (1 for
 * memory or I/O), or 0 when the run finished.
 */
int acq_cli_unfinished(int rc, const struct acq_result *res, const struct ad_error *err);

/* The summary: run file, status, rows, and (show_trigger) peak or no trigger, clipping. */
void acq_cli_print_result(const char *path, const struct acq_result *res, int show_trigger);

/* Exit status of a finished run: 0, or 1 with the error / cancellation said on stderr. */
int acq_cli_exit_status(int rc, const struct acq_result *res, const struct ad_error *err,
			const char *path);

/*
 * The end of every acquisition: a run that recorded nothing is said
 * (acq_cli_unfinished), else the summary (show_trigger as above); the
 * exit status.
 */
int acq_cli_end(int rc, const struct acq_result *res, const struct ad_error *err,
		const char *path, int show_trigger);

#endif
