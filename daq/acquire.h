/*
 * acquire.h - the acquisition loop as a library (no printing): opens the
 * rig's device, streams its channels, keeps a pre-trigger ring buffer,
 * triggers at the fire command, on a threshold or at once, writes the run
 * file incrementally (docs/runfile.md), and stops after burnout plus the
 * tail, at the maximum duration, or on request.
 *
 * Used by `aerodaq fire` and `aerodaq swing` (analysis/cmd/) and, for
 * the igniter safety sequence, through the per-iteration hook.
 *
 * Stop requests (STYLE.md §7) belong to the caller: acq_options points
 * at its counter, which its SIGINT/SIGTERM handler raises with the
 * async-signal-safe acq_request_stop() (the handler's own static
 * sig_atomic_t is the one global a signal needs; two acquisitions, or
 * two tests, never share one). The loop reads the counter between
 * reads. The first request stops cleanly and keeps the data: after the
 * trigger it records tail_s more (the post-burn window the analysis
 * needs), then finishes with status complete, reason "stopped by the
 * user at t=..."; before the trigger it stops at once. A second request
 * cancels at once: the file is still closed properly, status incomplete,
 * reason "cancelled".
 */
#ifndef DAQ_ACQUIRE_H
#define DAQ_ACQUIRE_H

#include <signal.h>
#include <stdint.h>

#include "common/err.h"
#include "daq/device.h"
#include "common/format/rig.h"

/* A stop-request counter saturates here (a held-down Ctrl-C cannot wrap it). */
#define ACQ_MAX_STOP_REQUESTS 1000

/* Stop at burnout: force below this fraction of the running peak ... */
#define ACQ_BURNOUT_FRACTION 0.05	/* the 5 %-of-peak rule, docs/static-fire.md */

/* What the status callback sees (at most every status_interval_s). */
struct acq_status {
	double elapsed_s;	/* wall-clock-free stream time since start, s */
	double time_s;		/* run time relative to the trigger; NAN before it */
	int triggered;
	double force_now;	/* trigger channel, latest scan, in its unit */
	double peak;		/* largest trigger-channel value since the trigger */
	const char *unit;	/* unit of force_now/peak */
	uint64_t samples;	/* scans read from the device so far */
	uint64_t written;	/* rows in the run file so far */
	uint64_t dropped;	/* scans lost (0 unless the device overran) */
	int stopping;		/* first stop request seen: recording the tail */
};

typedef void (*acq_status_fn)(const struct acq_status *st, void *user);

/*
 * The per-iteration hook, called after every chunk read from the device
 * (and when a read timed out): the igniter safety sequence runs here.
 * It may set trigger = 1 (the run's t = 0 is then `scan`, the next scan
 * to be read: e.g. when the firing pulse starts) and stop = 1 (clean
 * stop). Returning a negative code aborts the run: the file is finished
 * as incomplete with err's message and acq_run returns that code.
 */
struct acq_iter {
	struct daq_device *dev;
	uint64_t scan;		/* next scan index of the stream */
	double stream_s;	/* scan / rate */
	int triggered;
	double force_now;
	int trigger;		/* out: trigger now */
	int stop;		/* out: stop cleanly */
	/*
	 * The latest scan in range units (volts), one per rig channel in rig
	 * order; NULL until the first scan arrived. The igniter's continuity
	 * check reads its channel here when it is streamed (a board's AI
	 * subdevice is busy while it streams: no single reading possible).
	 */
	const double *volts_now;
	size_t n_channels;
};

typedef int (*acq_hook_fn)(struct acq_iter *it, void *user, struct ad_error *err);

struct acq_options {
	const struct rig *rig;
	const char *device;	/* URI overriding rig->device; NULL: the rig's */
	const char *out_path;
	int overwrite;
	double duration_s;	/* > 0 overrides rig->max_duration_s */
	const char *note;	/* "# note: ..." in the run file; NULL: none */
	acq_status_fn status;
	void *status_user;
	double status_interval_s;	/* default 0.1 */
	acq_hook_fn hook;
	void *hook_user;
	/*
	 * 1: the hook runs the igniter sequence and sets trigger itself, so
	 * trigger = command needs no simulated fire command.
	 */
	int hook_triggers;
	/* The caller's count of stop requests (see the top); NULL: none come. */
	volatile sig_atomic_t *stop_requests;
};

enum acq_stop {
	ACQ_STOP_BURNOUT = 0,	/* burnout plus tail */
	ACQ_STOP_DURATION,	/* max_duration_s */
	ACQ_STOP_USER,		/* first stop request */
	ACQ_STOP_CANCEL,	/* second stop request */
	ACQ_STOP_END,		/* the device ended (counted stream, replay) */
	ACQ_STOP_HOOK,		/* the hook asked to stop */
	ACQ_STOP_ERROR,		/* overrun or another failure */
};

struct acq_result {
	int finished;		/* the run file was written and closed */
	enum acq_stop stop;
	int complete;		/* the run file's status */
	char reason[256];	/* the run file's "# reason:" */
	double rate_hz;		/* actual scan rate */
	int triggered;
	uint64_t trigger_scan;	/* stream scan index of t = 0 */
	uint64_t scans_read;
	uint64_t rows_written;
	double first_time_s, last_time_s;	/* of the written rows */
	double peak;		/* trigger channel, after the trigger */
	double peak_time_s;
	uint64_t clipped;	/* samples at raw 0 or maxdata, all channels */
	char trigger_unit[16];
};

/*
 * Runs one acquisition. Returns 0 when the run file was finished (also
 * after a stop request or cancellation: see res->stop), or a negative
 * code: setup errors (device, channels, rate, file) before anything was
 * recorded, AD_ERR_OVERRUN or another device error after the file was
 * finished as incomplete. err names the rig key to fix for setup errors.
 */
int acq_run(const struct acq_options *opts, struct acq_result *res, struct ad_error *err);

/*
 * One stop request on the caller's counter (see the top of this file):
 * async-signal-safe, one call per Ctrl-C.
 */
static inline void acq_request_stop(volatile sig_atomic_t *requests)
{
	if (*requests < ACQ_MAX_STOP_REQUESTS)
		*requests = *requests + 1;
}

/*
 * Column name of a channel's physical value: "NAME_UNIT" with the unit
 * lower-cased and anything but letters/digits as '_' ("thrust_n",
 * "pc_pa", "case_degc").
 */
void acq_column_name(const struct rig_channel *ch, char *buf, size_t size);

#endif
