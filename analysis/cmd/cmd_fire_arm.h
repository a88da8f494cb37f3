/*
 * fire_arm.h - `aerodaq fire --arm`: the igniter safety sequence
 * (daq/igniter.h) run from the acquisition loop's hook, with the
 * keyboard: typed confirmation of the rig's name, any key or Ctrl-C
 * aborting at every step (the terminal is in non-canonical mode while
 * armed and restored on every exit path), a live countdown, and the
 * run's trigger at the firing pulse so the pre-trigger captures ignition.
 *
 * This is command-line glue: it prints to stderr (the igniter library
 * itself never prints).
 */
#ifndef DAQ_FIRE_ARM_H
#define DAQ_FIRE_ARM_H

#include "common/err.h"
#include "daq/acquire.h"
#include "common/format/rig.h"

struct fire_arm;	/* opaque */

/*
 * Checks that the sequence can run: the rig has an [igniter] section;
 * `yes` (skip the typed confirmation) only on a sim: device (uri is the
 * device actually used). Errors name the rig key or the option.
 */
int fire_arm_new(const struct rig *rig, const char *uri, int yes, struct fire_arm **out,
		 struct ad_error *err);
/* Hooks the sequence into o (hook, hook_user, hook_triggers). */
void fire_arm_attach(struct fire_arm *fa, struct acq_options *o);
/*
 * Installs the SIGINT/SIGTERM/SIGHUP/SIGPIPE/SIGQUIT/SIGTSTP handlers of the armed run:
 * the first signal aborts the sequence (output low first, reported) and
 * stops the acquisition cleanly through the hook; a second cancels it
 * through stop_requests (acq_options.stop_requests).
 */
void fire_arm_install_signals(volatile sig_atomic_t *stop_requests);
/*
 * After acq_run: if the run ended on a device error the igniter never saw
 * (an overrun, a lost device), the device has been closed, and daq_close
 * drove the output low; the failure is now reported. Restores the
 * terminal. Returns 0 if the sequence fired and ended safely, else the
 * sequence's error code (err).
 */
int fire_arm_finish(struct fire_arm *fa, int acq_rc, const struct ad_error *acq_err,
		    struct ad_error *err);
/* Restores the terminal, frees. NULL ok. */
void fire_arm_free(struct fire_arm *fa);

#endif
