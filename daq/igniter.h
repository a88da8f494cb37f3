/*
 * igniter.h - the igniter safety sequence as a library (docs/hardware.md,
 * "The safety sequence": NAR / NFPA 1127 / UKRA practice):
 *
 *   Disarmed -> Armed -> Continuity checked -> Countdown -> Firing -> Safe
 *
 * igniter_arm() arms (the output is configured and driven low) and starts
 * the arming timeout; igniter_confirm() takes what the user typed, which
 * must be the rig's name, then checks continuity (an open or shorted
 * igniter refuses, with the reading) and starts the countdown;
 * igniter_step(), called from the acquisition loop, times out the arming,
 * counts down, raises the output for the firing pulse (at most
 * IGNITER_PULSE_CAP_S) and drops it. igniter_abort() (any key, Ctrl-C, a
 * signal) and igniter_fail() (an error, a lost device) work in every
 * state. Every abort, refusal, timeout and failure drives the output low
 * FIRST and reports after.
 *
 * The library never prints: it reports through the status callback.
 * Times are the caller's monotonic clock in seconds (ad_now_s()).
 */
#ifndef DAQ_IGNITER_H
#define DAQ_IGNITER_H

#include "common/err.h"
#include "daq/device.h"

/* The firing output is never held longer: a few seconds at most, with a
 * hard cap (docs/hardware.md, "The safety sequence"). */
#define IGNITER_PULSE_CAP_S 3.0

enum igniter_state {
	IGNITER_DISARMED = 0,
	IGNITER_ARMED,		/* waiting for the typed confirmation */
	IGNITER_CONTINUITY,	/* continuity checked (passes at once to countdown) */
	IGNITER_COUNTDOWN,
	IGNITER_FIRING,		/* output high */
	IGNITER_SAFE,		/* output low; the sequence is over */
};

enum igniter_event {
	IGNITER_EV_STATE = 0,	/* entered status->state */
	IGNITER_EV_TICK,	/* countdown: remaining whole seconds changed */
	IGNITER_EV_REFUSED,	/* wrong confirmation, open/shorted igniter */
	IGNITER_EV_ABORTED,	/* user abort, signal, arming timeout */
	IGNITER_EV_FAILED,	/* device error, lost device */
};

struct igniter_status {
	enum igniter_event event;
	enum igniter_state state;
	double remaining_s;	/* arming: time left; countdown: to firing; firing: pulse left */
	double continuity_v;	/* last continuity reading, NAN if none */
	const char *message;	/* human text ("continuity 1.16 V: good") */
};

typedef void (*igniter_status_fn)(const struct igniter_status *st, void *user);

struct igniter_config {
	const char *rig_name;		/* to be typed to confirm arming */
	struct daq_output_req output;
	int continuity_present;
	struct daq_channel_req continuity;
	double continuity_min_v, continuity_max_v;	/* good reading window */
	double arm_timeout_s;		/* Armed without confirmation: abort */
	double countdown_s;		/* >= 0 */
	double pulse_s;			/* (0, IGNITER_PULSE_CAP_S] */
};

/*
 * How the igniter reaches the hardware. NULL in igniter_new: the device's
 * daq_output_configure / daq_output_set / daq_read_single. Tests put a
 * recorder in between.
 */
struct igniter_io {
	int (*output_configure)(void *user, const struct daq_output_req *req,
				struct ad_error *err);
	int (*output_set)(void *user, int on, struct ad_error *err);
	int (*read_single)(void *user, const struct daq_channel_req *ch, double *v,
			   struct ad_error *err);
	void *user;
};

struct igniter;	/* opaque */

/*
 * Validates cfg (errors name the rig key: "[igniter] pulse_s = 5: ...")
 * and creates a Disarmed igniter on dev. Touches no output. The config is
 * copied (rig_name too). Caller frees with igniter_free.
 */
int igniter_new(struct daq_device *dev, const struct igniter_config *cfg,
		const struct igniter_io *io, igniter_status_fn fn, void *user,
		struct igniter **out, struct ad_error *err);
/* Drives the output low if it was ever configured, then frees. NULL ok. */
void igniter_free(struct igniter *ig);

/* Disarmed -> Armed: configures the output (low) and starts the timeout. */
int igniter_arm(struct igniter *ig, double now_s, struct ad_error *err);
/*
 * Armed: typed must equal the rig name (surrounding blanks ignored), else
 * the sequence is refused (AD_ERR_SAFETY). Then the continuity check:
 * latest_v is the continuity channel's latest streamed reading in volts,
 * or NULL to take one with read_single. Outside [min, max] refuses with
 * the reading; in range enters the countdown.
 */
int igniter_confirm(struct igniter *ig, const char *typed, const double *latest_v,
		    double now_s, struct ad_error *err);
/*
 * Advances timers: arming timeout, countdown ticks, firing, end of pulse.
 * Returns 1 when the sequence has ended safely after the pulse, 0 while it
 * goes on, a negative code when it was aborted, refused or failed (err).
 */
int igniter_step(struct igniter *ig, double now_s, struct ad_error *err);
/* User abort / signal: output low first, then reported. reason: "Ctrl-C". */
void igniter_abort(struct igniter *ig, const char *reason);
/* Device error / lost device: output low first, then reported. */
void igniter_fail(struct igniter *ig, const struct ad_error *cause);

enum igniter_state igniter_state(const struct igniter *ig);
/* 1 if the output is (believed) high. */
int igniter_output_on(const struct igniter *ig);
/* 1 once the firing pulse started; *t_s its start time. */
int igniter_fired(const struct igniter *ig, double *t_s);
/* "disarmed", "armed", "continuity", "countdown", "firing", "safe". */
const char *igniter_state_name(enum igniter_state s);

#endif
