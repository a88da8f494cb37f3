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

/*
 * SIGINT and SIGTERM ask the loop to stop (the first Ctrl-C keeps the
 * data, a second cancels: acquire.h); SIGHUP and SIGPIPE (a lost link)
 * ask for the first Ctrl-C's clean stop once and never cancel. No
 * SA_RESTART, so a blocked read returns at once. _restore puts the
 * default handlers back.
 */
void acq_cli_signals_install(void);
void acq_cli_signals_restore(void);

/*
 * After acq_run: a run that recorded nothing (a setup error, which names
 * the rig key to fix) exits here with 2 (1 for memory or I/O).
 */
void acq_cli_die_if_unfinished(int rc, const struct acq_result *res,
			       const struct ad_error *err);

/* The summary: run file, status, rows, and (show_trigger) peak or no trigger, clipping. */
void acq_cli_print_result(const char *path, const struct acq_result *res, int show_trigger);

/* Exit status of a finished run: 0, or 1 with the error / cancellation said on stderr. */
int acq_cli_exit_status(int rc, const struct acq_result *res, const struct ad_error *err,
			const char *path);

#endif
