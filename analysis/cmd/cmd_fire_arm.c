/*
 * fire_arm.c - `aerodaq fire --arm` (fire_arm.h): the igniter sequence in
 * the acquisition hook, the keyboard and the live display.
 *
 * Order of events (users.md, safety sequence):
 *   acquisition starts (pre-trigger ring filling) -> first hook call:
 *   Armed, prompt for the rig's name (arm_timeout_s) -> Enter: continuity
 *   check -> countdown (live T-n) -> firing pulse: the run's trigger ->
 *   Safe; the acquisition goes on to burnout plus the tail.
 * Any key after the confirmation, Escape while typing, Ctrl-C or another
 * signal at any point aborts: output low first (igniter.c), then the
 * report here, then a clean stop of the acquisition.
 */
#include <errno.h>
#include <poll.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <termios.h>
#include <unistd.h>

#include "analysis/cmd/cli.h"
#include "common/util.h"
#include "analysis/cmd/cmd_fire_arm.h"
#include "daq/igniter.h"
#include "daq/wiring.h"

struct fire_arm {
	const struct rig *rig;
	int yes;
	struct igniter *ig;
	struct daq_device *dev;	/* valid only inside the hook / acq_run */
	int cont_idx;		/* rig channel streaming the continuity sense, -1 */
	int tty_in, tty_err;
	int stdin_open;
	char line[256];
	size_t len;
	int triggered;
	int ended_reported;	/* the sequence's end was printed */
	int result;		/* 0 fired and safe; < 0 aborted/refused/failed */
	char result_msg[1024];
	int started;
	int prompt_open, tick_open;	/* a display line waits for its newline */
	double wall0_s, stream0_s, last_now_s;	/* the sequence clock */
};

/* ---- signals (async-signal-safe: flags only) ------------------------- */

static volatile sig_atomic_t arm_signal;	/* last signal number */
static volatile sig_atomic_t arm_signals;	/* how many */

static void on_arm_signal(int sig)
{
	arm_signal = sig;
	arm_signals++;
	/* The second signal cancels the acquisition outright (acquire.h). */
	if (arm_signals >= 2) {
		acq_request_stop();
		acq_request_stop();
	}
}

void fire_arm_install_signals(void)
{
	/* Ctrl-Z would freeze the process with the output possibly high: abort. */
	static const int sigs[] = { SIGINT, SIGTERM, SIGHUP, SIGQUIT, SIGTSTP };

	cli_catch_signals(on_arm_signal, sigs, AD_ARRAY_SIZE(sigs));
	arm_signal = 0;
	arm_signals = 0;
}

/* ---- terminal -------------------------------------------------------- */

static struct termios saved_tio;
static int tio_saved;

static void term_restore(void)
{
	if (tio_saved) {
		tcsetattr(STDIN_FILENO, TCSANOW, &saved_tio);
		tio_saved = 0;
	}
}

/*
 * Non-canonical, no echo (we echo the typed name ourselves), signals kept
 * (Ctrl-C stays SIGINT): every key reaches the hook at once.
 */
static void term_raw(void)
{
	static int registered;
	struct termios t;
	if (tio_saved || tcgetattr(STDIN_FILENO, &saved_tio) != 0)
		return;
	t = saved_tio;
	t.c_lflag &= ~(tcflag_t)(ICANON | ECHO);
	t.c_cc[VMIN] = 0;
	t.c_cc[VTIME] = 0;
	if (tcsetattr(STDIN_FILENO, TCSANOW, &t) != 0)
		return;
	tio_saved = 1;
	if (!registered) {
		atexit(term_restore);	/* every way out of the program */
		registered = 1;
	}
}

/* ---- reporting ------------------------------------------------------- */

static void on_status(const struct igniter_status *st, void *user)
{
	struct fire_arm *fa = user;
	const char *cmd = cli_command();
	if (st->event == IGNITER_EV_TICK) {
		if (fa->tty_err) {
			fprintf(stderr, "\r%s: T-%s ", cmd, st->message);
			fa->tick_open = 1;
		}
		else
			fprintf(stderr, "%s: T-%s\n", cmd, st->message);
		return;
	}
	if (fa->prompt_open) {	/* end the "rig name> " line first */
		fputc('\n', stderr);
		fa->prompt_open = 0;
	} else if (fa->tty_err && fa->tick_open) {
		fputc('\n', stderr);
	}
	fa->tick_open = 0;
	fprintf(stderr, "%s: %s\n", cmd, st->message);
	if (st->event != IGNITER_EV_STATE)
		fa->ended_reported = 1;
	if (st->state == IGNITER_ARMED && st->event == IGNITER_EV_STATE) {
		fprintf(stderr, "%s: rig name> ", cmd);
		fa->prompt_open = 1;
	}
	fflush(stderr);
}

/* ---- igniter io through the device of the running acquisition -------- */

static int io_config(void *user, const struct daq_output_req *req, struct ad_error *err)
{
	struct fire_arm *fa = user;
	return daq_output_configure(fa->dev, req, err);
}

/*
 * After acq_run the device is closed, and daq_close drove the output low
 * before anything else: "low" is then already true.
 */
static int io_set(void *user, int on, struct ad_error *err)
{
	struct fire_arm *fa = user;
	if (!fa->dev)
		return on ? ad_error_set(err, AD_ERR_DEVICE, "the device is closed") : 0;
	return daq_output_set(fa->dev, on, err);
}

static int io_read(void *user, const struct daq_channel_req *ch, double *v,
		   struct ad_error *err)
{
	struct fire_arm *fa = user;
	if (!fa->dev)
		return ad_error_set(err, AD_ERR_DEVICE, "the device is closed");
	return daq_read_single(fa->dev, ch, v, err);
}

/* ---- setup ----------------------------------------------------------- */

int fire_arm_new(const struct rig *rig, const char *uri, int yes, struct fire_arm **out,
		 struct ad_error *err)
{
	const struct rig_igniter *ri = &rig->igniter;
	if (!ri->present)
		return ad_error_set(err, AD_ERR_ARG,
				    "%s: --arm needs an [igniter] section (output, continuity "
				    "channel, countdown; docs/hardware.md)", rig->path);
	if (yes && strncmp(uri, "sim:", 4) != 0)
		return ad_error_set(err, AD_ERR_ARG,
				    "--yes is accepted only on a simulated device (sim:...); on %s "
				    "type the rig's name when asked", uri);
	struct fire_arm *fa = calloc(1, sizeof(*fa));
	if (!fa)
		return ad_error_set(err, AD_ERR_NOMEM, "out of memory");
	fa->rig = rig;
	fa->yes = yes;
	fa->cont_idx = -1;
	for (size_t c = 0; ri->continuity_present && c < rig->n_channels; c++) {
		const struct rig_channel *ch = &rig->channels[c];
		if (ch->channel == ri->continuity.channel &&
		    ch->subdevice == ri->continuity.subdevice) {
			fa->cont_idx = (int)c;
			break;
		}
	}
	fa->tty_in = isatty(STDIN_FILENO);
	fa->tty_err = isatty(STDERR_FILENO);
	fa->stdin_open = 1;
	fa->result = AD_ERR_SAFETY;
	snprintf(fa->result_msg, sizeof(fa->result_msg), "the firing sequence did not run");

	struct igniter_config cfg = {
		.rig_name = rig->name,
		.output = daq_req_of_output(&ri->output),
		.continuity_present = ri->continuity_present,
		.continuity = daq_req_of_address(&ri->continuity, "continuity"),
		.continuity_min_v = ri->continuity_min,
		.continuity_max_v = ri->continuity_max,
		.arm_timeout_s = ri->arm_timeout_s,
		.countdown_s = ri->countdown_s,
		.pulse_s = ri->pulse_s,
	};
	struct igniter_io io = { io_config, io_set, io_read, fa };
	int rc = igniter_new(NULL, &cfg, &io, on_status, fa, &fa->ig, err);
	if (rc) {
		ad_error_prefix(err, "%s", rig->path);
		free(fa);
		return rc;
	}
	*out = fa;
	return 0;
}

/* ---- the keyboard ---------------------------------------------------- */

/* Reads what is waiting on stdin; returns 1 if an abort key came. */
static int poll_keys(struct fire_arm *fa, double now, const double *latest_v,
		     struct ad_error *err, int *confirmed_rc)
{
	struct pollfd p = { STDIN_FILENO, POLLIN, 0 };
	char buf[64];
	*confirmed_rc = 1;	/* 1: nothing confirmed in this call */
	while (fa->stdin_open && poll(&p, 1, 0) > 0) {
		ssize_t n = read(STDIN_FILENO, buf, sizeof(buf));
		if (n < 0 && (errno == EINTR || errno == EAGAIN))
			return 0;
		if (n <= 0) {
			fa->stdin_open = 0;	/* EOF: no more keys (signals still abort) */
			if (igniter_state(fa->ig) == IGNITER_ARMED) {
				fa->line[fa->len] = '\0';
				*confirmed_rc = igniter_confirm(fa->ig, fa->line, latest_v, now, err);
			}
			return 0;
		}
		for (ssize_t i = 0; i < n; i++) {
			unsigned char ch = (unsigned char)buf[i];
			if (igniter_state(fa->ig) != IGNITER_ARMED)
				return 1;	/* any key aborts after the confirmation */
			if (ch == 0x1b || ch == 0x04)
				return 1;	/* Escape, Ctrl-D */
			if (ch == '\n' || ch == '\r') {
				fa->line[fa->len] = '\0';
				if (fa->tty_in) {
					fputc('\n', stderr);
					fa->prompt_open = 0;
				}
				*confirmed_rc = igniter_confirm(fa->ig, fa->line, latest_v, now, err);
				if (*confirmed_rc < 0)
					return 0;
				/* keys typed ahead after Enter abort the countdown */
				continue;
			}
			if ((ch == 0x7f || ch == 0x08) && fa->len > 0) {
				fa->len--;
				if (fa->tty_in)
					fputs("\b \b", stderr);
				continue;
			}
			if (ch >= 0x20 && fa->len + 1 < sizeof(fa->line)) {
				fa->line[fa->len++] = (char)ch;
				if (fa->tty_in)
					fputc(ch, stderr);
			}
		}
		fflush(stderr);
	}
	return 0;
}

static const char *signame(int sig)
{
	switch (sig) {
	case SIGINT: return "Ctrl-C (SIGINT)";
	case SIGTERM: return "SIGTERM";
	case SIGHUP: return "SIGHUP (terminal lost)";
	case SIGQUIT: return "SIGQUIT";
	case SIGTSTP: return "Ctrl-Z (SIGTSTP)";
	default: return "signal";
	}
}

/* Records how the sequence ended, for fire_arm_finish and the hook's error. */
static int sequence_over(struct fire_arm *fa, int rc, const struct ad_error *e)
{
	fa->result = rc;
	ad_strlcpy(fa->result_msg, e && e->msg[0] ? e->msg : "aborted", sizeof(fa->result_msg));
	term_restore();
	return rc;
}

static int arm_hook(struct acq_iter *it, void *user, struct ad_error *err)
{
	struct fire_arm *fa = user;
	struct ad_error e = CLI_ERROR;
	int rc;

	fa->dev = it->dev;
	if (!fa->started) {
		fa->wall0_s = ad_now_s();
		fa->stream0_s = it->stream_s;
	}
	/*
	 * The sequence clock: the later of wall-clock time and stream time
	 * since arming. On hardware they agree; if the device stalls, wall
	 * time still ends the pulse; a simulated stand at speed=max runs the
	 * sequence at stream speed (fast tests). Never behind the wall clock,
	 * so no pulse lasts longer than pulse_s.
	 */
	double now = ad_now_s() - fa->wall0_s;
	if (it->stream_s - fa->stream0_s > now)
		now = it->stream_s - fa->stream0_s;
	if (now < fa->last_now_s)
		now = fa->last_now_s;
	fa->last_now_s = now;
	if (!fa->started) {
		fa->started = 1;
		if (arm_signal) {	/* Ctrl-C before arming: never arm */
			ad_error_set(&e, AD_ERR_INTERRUPTED, "%s before arming: not armed",
				     signame(arm_signal));
			return ad_error_set(err, sequence_over(fa, AD_ERR_INTERRUPTED, &e), "%s",
					    e.msg);
		}
		if (fa->tty_in)
			term_raw();
		rc = igniter_arm(fa->ig, now, &e);
		if (rc)
			return ad_error_set(err, sequence_over(fa, rc, &e), "%s", e.msg);
		if (fa->yes) {
			fprintf(stderr, "%s (--yes on a simulated device)\n", fa->rig->name);
			fa->prompt_open = 0;
			ad_strlcpy(fa->line, fa->rig->name, sizeof(fa->line));
			fa->len = strlen(fa->line);
			const double *lp = fa->cont_idx >= 0 && it->volts_now
						   ? &it->volts_now[fa->cont_idx] : NULL;
			rc = igniter_confirm(fa->ig, fa->line, lp, now, &e);
			if (rc)
				return ad_error_set(err, sequence_over(fa, rc, &e), "%s", e.msg);
		}
	}
	enum igniter_state st = igniter_state(fa->ig);
	int over = fa->result != AD_ERR_SAFETY || st == IGNITER_SAFE;

	/* A signal: abort the sequence (output low first), stop cleanly. */
	if (arm_signal) {
		int sig = arm_signal;
		arm_signal = 0;
		if (!over && st != IGNITER_DISARMED) {
			char why[64];
			snprintf(why, sizeof(why), "%s", signame(sig));
			igniter_abort(fa->ig, why);
			igniter_step(fa->ig, now, &e);
			return ad_error_set(err, sequence_over(fa, AD_ERR_INTERRUPTED, &e), "%s", e.msg);
		}
		it->stop = 1;	/* after the pulse: Ctrl-C stops and keeps the data */
		return 0;
	}
	if (over)
		return 0;

	/* Keys: the confirmation while armed, then any key aborts. */
	int crc = 1;
	/* a streamed continuity channel is read from the stream (its AI
	 * subdevice is busy: no single reading) */
	const double *lp = fa->cont_idx >= 0 && it->volts_now ? &it->volts_now[fa->cont_idx]
							      : NULL;
	int abort_key = poll_keys(fa, now, lp, &e, &crc);
	if (crc < 0)
		return ad_error_set(err, sequence_over(fa, crc, &e), "%s", e.msg);
	if (abort_key) {
		igniter_abort(fa->ig, "key pressed");
		igniter_step(fa->ig, now, &e);
		return ad_error_set(err, sequence_over(fa, AD_ERR_INTERRUPTED, &e), "%s", e.msg);
	}

	rc = igniter_step(fa->ig, now, &e);
	if (rc < 0)
		return ad_error_set(err, sequence_over(fa, rc, &e), "%s", e.msg);
	if (igniter_fired(fa->ig, NULL) && !fa->triggered) {
		fa->triggered = 1;
		it->trigger = 1;	/* t = 0 at the firing pulse */
	}
	if (rc == 1) {
		fa->result = 0;
		fa->result_msg[0] = '\0';
		term_restore();	/* safe: keys no longer abort; Ctrl-C stops */
	}
	return 0;
}

void fire_arm_attach(struct fire_arm *fa, struct acq_options *o)
{
	o->hook = arm_hook;
	o->hook_user = fa;
	o->hook_triggers = 1;
}

int fire_arm_finish(struct fire_arm *fa, int acq_rc, const struct ad_error *acq_err,
		    struct ad_error *err)
{
	fa->dev = NULL;	/* closed by acq_run: daq_close drove the output low */
	if (fa->started && fa->result == AD_ERR_SAFETY && !fa->ended_reported &&
	    igniter_state(fa->ig) != IGNITER_SAFE) {
		/* The run ended under the sequence (overrun, lost device, setup):
		 * the output is already low; report it as the sequence's failure. */
		struct ad_error cause = CLI_ERROR;
		ad_error_set(&cause, acq_rc ? acq_rc : AD_ERR_DEVICE, "%s",
			     acq_rc && acq_err && acq_err->msg[0] ? acq_err->msg
								 : "the acquisition ended");
		igniter_fail(fa->ig, &cause);
		struct ad_error e = CLI_ERROR;
		igniter_step(fa->ig, fa->last_now_s, &e);
		sequence_over(fa, cause.code, &e);
	}
	term_restore();
	if (!fa->started)
		return ad_error_set(err, AD_ERR_SAFETY, "the firing sequence did not start");
	if (fa->result)
		return ad_error_set(err, fa->result, "%s", fa->result_msg);
	return 0;
}

void fire_arm_free(struct fire_arm *fa)
{
	if (!fa)
		return;
	term_restore();
	fa->dev = NULL;
	igniter_free(fa->ig);	/* no device: nothing is touched */
	free(fa);
}
