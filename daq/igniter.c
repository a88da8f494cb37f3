/*
 * igniter.c - the igniter safety state machine (igniter.h; docs/hardware.md,
 * "The safety sequence").
 *
 * One rule shapes the code: on every path that ends the sequence other
 * than the planned end of the pulse, the output is driven low before
 * anything is reported (safe_low() first, report() second), so a status
 * callback that blocks, prints slowly or exits never leaves the igniter
 * powered.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common/util.h"
#include "daq/igniter.h"

struct igniter {
	struct daq_device *dev;
	struct igniter_config cfg;
	char rig_name[128];
	struct igniter_io io;
	igniter_status_fn fn;
	void *user;

	enum igniter_state state;
	int output_configured;	/* output_configure succeeded: it can be driven */
	int output_on;
	double armed_at_s, countdown_at_s, fired_at_s;
	int fired;
	int last_tick;		/* whole seconds last reported in the countdown */
	double continuity_v;
	int ended;		/* aborted, refused or failed */
	int end_code;
	char end_msg[2600];
};

static int dev_output_configure(void *user, const struct daq_output_req *req,
				struct ad_error *err)
{
	return daq_output_configure(user, req, err);
}

static int dev_output_set(void *user, int on, struct ad_error *err)
{
	return daq_output_set(user, on, err);
}

static int dev_read_single(void *user, const struct daq_channel_req *ch, double *v,
			   struct ad_error *err)
{
	return daq_read_single(user, ch, v, err);
}

const char *igniter_state_name(enum igniter_state s)
{
	static const char *const names[] = { "disarmed", "armed", "continuity",
					     "countdown", "firing", "safe" };
	return (unsigned)s < AD_ARRAY_SIZE(names) ? names[s] : "?";
}

static void report(struct igniter *ig, enum igniter_event ev, double remaining_s,
		   const char *msg)
{
	if (!ig->fn)
		return;
	struct igniter_status st = { ev, ig->state, remaining_s, ig->continuity_v, msg };
	ig->fn(&st, ig->user);
}

/*
 * Drives the output low (twice if the first write fails: a glitch must
 * not leave it on). Returns 0 or the error of the last attempt.
 */
static int safe_low(struct igniter *ig, struct ad_error *err)
{
	int rc = 0;
	if (!ig->output_configured)
		return 0;
	for (int attempt = 0; attempt < 2; attempt++) {
		rc = ig->io.output_set(ig->io.user, 0, err);
		if (rc == 0)
			break;
	}
	if (rc == 0)
		ig->output_on = 0;
	return rc;
}

/* Ends the sequence: output low first, then the report. */
static void end_sequence(struct igniter *ig, enum igniter_event ev, int code,
			 const char *msg)
{
	struct ad_error lowerr = AD_ERROR_INIT(NULL);
	int lowrc = safe_low(ig, &lowerr);
	ig->state = IGNITER_SAFE;
	ig->ended = 1;
	ig->end_code = code;
	if (lowrc < 0)
		snprintf(ig->end_msg, sizeof(ig->end_msg),
			 "%s; AND THE OUTPUT COULD NOT BE DRIVEN LOW (%s): remove the interlock now",
			 msg, lowerr.msg);
	else
		snprintf(ig->end_msg, sizeof(ig->end_msg), "%s; output low", msg);
	report(ig, ev, 0.0, ig->end_msg);
}

int igniter_new(struct daq_device *dev, const struct igniter_config *cfg,
		const struct igniter_io *io, igniter_status_fn fn, void *user,
		struct igniter **out, struct ad_error *err)
{
	if (!cfg->rig_name || !*cfg->rig_name)
		return ad_error_set(err, AD_ERR_ARG,
				    "[rig] name: the rig needs a name to type when arming");
	if (!(cfg->pulse_s > 0) || cfg->pulse_s > IGNITER_PULSE_CAP_S)
		return ad_error_set(err, AD_ERR_RANGE,
				    "[igniter] pulse_s = %g: expected more than 0 and at most %g s "
				    "(the hard cap of the firing pulse)", cfg->pulse_s,
				    IGNITER_PULSE_CAP_S);
	if (!(cfg->countdown_s >= 0) || cfg->countdown_s > 600)
		return ad_error_set(err, AD_ERR_RANGE,
				    "[igniter] countdown_s = %g: expected 0..600 s", cfg->countdown_s);
	if (!(cfg->arm_timeout_s > 0) || cfg->arm_timeout_s > 600)
		return ad_error_set(err, AD_ERR_RANGE,
				    "[igniter] arm_timeout_s = %g: expected more than 0 and at most 600 s",
				    cfg->arm_timeout_s);
	if (!cfg->continuity_present)
		return ad_error_set(err, AD_ERR_SAFETY,
				    "[igniter] continuity_channel is not set: the firing sequence "
				    "checks the igniter's continuity before the countdown");
	if (!(cfg->continuity_min_v < cfg->continuity_max_v))
		return ad_error_set(err, AD_ERR_RANGE,
				    "[igniter] continuity_min_v = %g, continuity_max_v = %g: expected "
				    "min < max", cfg->continuity_min_v, cfg->continuity_max_v);
	if (cfg->output.analog && !isfinite(cfg->output.on_value))
		return ad_error_set(err, AD_ERR_RANGE, "[igniter] on_voltage: expected a number");
	struct igniter *ig = calloc(1, sizeof(*ig));
	if (!ig)
		return ad_error_set(err, AD_ERR_NOMEM, "out of memory");
	ig->dev = dev;
	ig->cfg = *cfg;
	ad_strlcpy(ig->rig_name, cfg->rig_name, sizeof(ig->rig_name));
	ig->cfg.rig_name = ig->rig_name;
	ig->cfg.continuity.name = "igniter";	/* messages name [igniter] continuity_* */
	if (io) {
		ig->io = *io;
	} else {
		ig->io.output_configure = dev_output_configure;
		ig->io.output_set = dev_output_set;
		ig->io.read_single = dev_read_single;
		ig->io.user = dev;
	}
	ig->fn = fn;
	ig->user = user;
	ig->state = IGNITER_DISARMED;
	ig->continuity_v = NAN;
	*out = ig;
	return 0;
}

void igniter_free(struct igniter *ig)
{
	if (!ig)
		return;
	safe_low(ig, NULL);
	free(ig);
}

static int ended_error(struct igniter *ig, struct ad_error *err)
{
	return ad_error_set(err, ig->end_code, "%s", ig->end_msg);
}

int igniter_arm(struct igniter *ig, double now_s, struct ad_error *err)
{
	if (ig->ended)
		return ended_error(ig, err);
	if (ig->state != IGNITER_DISARMED)
		return ad_error_set(err, AD_ERR_SAFETY, "igniter: already armed");
	int rc = ig->io.output_configure(ig->io.user, &ig->cfg.output, err);
	if (rc < 0) {
		char msg[1100];
		snprintf(msg, sizeof(msg), "cannot arm: %s", err ? err->msg : "output");
		/* Never configured: nothing to drive (daq_close drives it low). */
		end_sequence(ig, IGNITER_EV_FAILED, rc, msg);
		return ad_error_set(err, rc, "%s", msg);
	}
	ig->output_configured = 1;
	ig->output_on = 0;
	ig->state = IGNITER_ARMED;
	ig->armed_at_s = now_s;
	char msg[256];
	snprintf(msg, sizeof(msg),
		 "ARMED: type the rig name \"%s\" and Enter within %.0f s to go on; any other "
		 "key or Ctrl-C aborts", ig->rig_name, ig->cfg.arm_timeout_s);
	report(ig, IGNITER_EV_STATE, ig->cfg.arm_timeout_s, msg);
	return ig->ended ? ended_error(ig, err) : 0;
}

/* The arming timeout; 1 if it expired (and the sequence ended). */
static int arm_expired(struct igniter *ig, double now_s)
{
	if (ig->state != IGNITER_ARMED || now_s - ig->armed_at_s < ig->cfg.arm_timeout_s)
		return 0;
	char msg[160];
	snprintf(msg, sizeof(msg), "arming timed out: no confirmation within %g s (arm_timeout_s)",
		 ig->cfg.arm_timeout_s);
	end_sequence(ig, IGNITER_EV_ABORTED, AD_ERR_SAFETY, msg);
	return 1;
}

int igniter_confirm(struct igniter *ig, const char *typed, const double *latest_v,
		    double now_s, struct ad_error *err)
{
	char buf[256], msg[1200];
	if (ig->ended)
		return ended_error(ig, err);
	if (ig->state != IGNITER_ARMED)
		return ad_error_set(err, AD_ERR_SAFETY, "igniter: confirmation while %s",
				    igniter_state_name(ig->state));
	if (arm_expired(ig, now_s))
		return ended_error(ig, err);
	ad_strlcpy(buf, typed ? typed : "", sizeof(buf));
	const char *t = ad_strtrim(buf);
	if (strcmp(t, ig->rig_name) != 0) {
		snprintf(msg, sizeof(msg), "not confirmed: typed \"%s\", the rig's name is \"%s\"",
			 t, ig->rig_name);
		end_sequence(ig, IGNITER_EV_REFUSED, AD_ERR_SAFETY, msg);
		return ended_error(ig, err);
	}

	/* Continuity: only now, as part of the countdown (docs/hardware.md). */
	double v;
	if (latest_v) {
		v = *latest_v;
	} else {
		struct ad_error rerr = AD_ERROR_INIT(NULL);
		int rc = ig->io.read_single(ig->io.user, &ig->cfg.continuity, &v, &rerr);
		if (rc < 0) {
			snprintf(msg, sizeof(msg), "continuity check failed: %s", rerr.msg);
			end_sequence(ig, IGNITER_EV_FAILED, rc, msg);
			return ended_error(ig, err);
		}
	}
	ig->continuity_v = v;
	if (!(v >= ig->cfg.continuity_min_v && v <= ig->cfg.continuity_max_v)) {
		/* The sense circuit (docs/hardware.md): a pull-up to the supply
		 * reads high with no igniter, a short on the firing line 0 V. */
		const char *what = !isfinite(v) ? "no valid reading"
				   : v > ig->cfg.continuity_max_v
					   ? "open igniter or broken firing line (reading above continuity_max_v)"
					   : "shorted firing line (reading below continuity_min_v)";
		snprintf(msg, sizeof(msg),
			 "continuity %.3f V outside %g..%g V (continuity_min_v..continuity_max_v): %s",
			 v, ig->cfg.continuity_min_v, ig->cfg.continuity_max_v, what);
		end_sequence(ig, IGNITER_EV_REFUSED, AD_ERR_SAFETY, msg);
		return ended_error(ig, err);
	}
	ig->state = IGNITER_CONTINUITY;
	snprintf(msg, sizeof(msg), "continuity %.3f V: good (%g..%g V)", v,
		 ig->cfg.continuity_min_v, ig->cfg.continuity_max_v);
	report(ig, IGNITER_EV_STATE, 0.0, msg);
	if (ig->ended)	/* the callback aborted (a key seen meanwhile) */
		return ended_error(ig, err);

	ig->state = IGNITER_COUNTDOWN;
	ig->countdown_at_s = now_s;
	ig->last_tick = (int)ceil(ig->cfg.countdown_s);
	snprintf(msg, sizeof(msg), "COUNTDOWN %g s: any key or Ctrl-C aborts", ig->cfg.countdown_s);
	report(ig, IGNITER_EV_STATE, ig->cfg.countdown_s, msg);
	if (ig->ended)
		return ended_error(ig, err);
	return igniter_step(ig, now_s, err) < 0 ? ended_error(ig, err) : 0;
}

int igniter_step(struct igniter *ig, double now_s, struct ad_error *err)
{
	char msg[160];
	if (ig->ended)
		return ended_error(ig, err);
	switch (ig->state) {
	case IGNITER_ARMED:
		if (arm_expired(ig, now_s))
			return ended_error(ig, err);
		return 0;
	case IGNITER_COUNTDOWN: {
		double left = ig->countdown_at_s + ig->cfg.countdown_s - now_s;
		if (left > 0) {
			int tick = (int)ceil(left);
			if (tick != ig->last_tick) {
				ig->last_tick = tick;
				snprintf(msg, sizeof(msg), "%d", tick);
				report(ig, IGNITER_EV_TICK, left, msg);
			}
			return ig->ended ? ended_error(ig, err) : 0;
		}
		/* Report first, then raise: anyone watching sees "FIRING"
		 * before the output can be high (the VM check relies on it). */
		ig->state = IGNITER_FIRING;
		ig->fired = 1;
		ig->fired_at_s = now_s;
		snprintf(msg, sizeof(msg), "FIRING: output on for %g s", ig->cfg.pulse_s);
		report(ig, IGNITER_EV_STATE, ig->cfg.pulse_s, msg);
		if (ig->ended)	/* aborted from the callback: never raise */
			return ended_error(ig, err);
		struct ad_error serr = AD_ERROR_INIT(NULL);
		int rc = ig->io.output_set(ig->io.user, 1, &serr);
		if (rc < 0) {
			char m2[1100];
			snprintf(m2, sizeof(m2), "firing failed: %s", serr.msg);
			end_sequence(ig, IGNITER_EV_FAILED, rc, m2);
			return ended_error(ig, err);
		}
		ig->output_on = 1;
		return 0;
	}
	case IGNITER_FIRING:
		if (now_s - ig->fired_at_s < ig->cfg.pulse_s)
			return 0;
		{
			struct ad_error lerr = AD_ERROR_INIT(NULL);
			if (safe_low(ig, &lerr) < 0) {
				char m2[1100];
				snprintf(m2, sizeof(m2), "end of the pulse: %s", lerr.msg);
				end_sequence(ig, IGNITER_EV_FAILED, AD_ERR_DEVICE, m2);
				return ended_error(ig, err);
			}
		}
		ig->state = IGNITER_SAFE;
		snprintf(msg, sizeof(msg), "SAFE: pulse of %.3f s ended, output low",
			 now_s - ig->fired_at_s);
		report(ig, IGNITER_EV_STATE, 0.0, msg);
		return 1;
	case IGNITER_SAFE:
		return 1;
	default:
		return 0;
	}
}

void igniter_abort(struct igniter *ig, const char *reason)
{
	char msg[300];
	if (ig->ended || (ig->state == IGNITER_SAFE && !ig->output_on))
		return;
	snprintf(msg, sizeof(msg), "ABORTED while %s: %s", igniter_state_name(ig->state),
		 reason ? reason : "abort");
	end_sequence(ig, IGNITER_EV_ABORTED, AD_ERR_INTERRUPTED, msg);
}

void igniter_fail(struct igniter *ig, const struct ad_error *cause)
{
	char msg[1200];
	if (ig->ended || (ig->state == IGNITER_SAFE && !ig->output_on))
		return;
	snprintf(msg, sizeof(msg), "FAILED while %s: %s", igniter_state_name(ig->state),
		 cause && cause->msg[0] ? cause->msg : "device error");
	end_sequence(ig, IGNITER_EV_FAILED, cause && cause->code ? cause->code : AD_ERR_DEVICE,
		     msg);
}

enum igniter_state igniter_state(const struct igniter *ig)
{
	return ig->state;
}

int igniter_output_on(const struct igniter *ig)
{
	return ig->output_on;
}

int igniter_fired(const struct igniter *ig, double *t_s)
{
	if (ig->fired && t_s)
		*t_s = ig->fired_at_s;
	return ig->fired;
}
