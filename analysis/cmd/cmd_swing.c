/*
 * cmd_swing.c - `aerodaq swing --rig R -o RUN`: balance acquisition
 * (angle, pitot and temperature channels) through the acquisition library
 * (daq/acquire.h), with a live display of angle and airspeed and the
 * releases as they happen; or `--from FILE` to turn a foreign CSV/TSV
 * with time and angle columns into a run file. docs/balance.md.
 */
#include <math.h>
#include <signal.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "analysis/cmd/cli.h"
#include "analysis/damping.h"
#include "analysis/oscill.h"
#include "common/log.h"
#include "common/util.h"
#include "analysis/cmd/cmd_acq.h"
#include "daq/acquire.h"
#include "daq/wiring.h"
#include "common/format/rig.h"
#include "common/format/runfile.h"
#include "common/format/series.h"

/* The live airspeed: ISA pressure until the run says otherwise (analysis/damping.h). */
/* A hold seen live: this many status readings within SWING_STILL_DEG. */
#define SWING_STILL_READINGS 4
#define SWING_STILL_DEG 0.2

int cmd_swing(int argc, char **argv);

struct swing_cli {
	struct acq_cli acq;
	const char *from;
	const char *angle_unit, *angle_col, *time_col, *time_unit;
};

#define OFF(f) offsetof(struct swing_cli, f)

static const struct cli_opt swing_opts[] = {
	{ .name = "rig", .short_name = 'r', .type = CLI_STRING, .off = OFF(acq.rig_path), .arg = "RIG",
	  .group = 1, .help = "rig file with [channel] and [balance] sections" },
	{ .name = "from", .type = CLI_STRING, .off = OFF(from), .arg = "FILE", .group = 1,
	  .help = "convert a foreign file instead of acquiring" },
	ACQ_CLI_OPTS(struct swing_cli),
	CLI_OPTS_ANGLE_RECORD(struct swing_cli),
};

static const struct cli_group swing_groups[] = { { 1, NULL, 1, NULL } };

static const struct cli_spec spec_swing = {
	.name = "swing",
	.usage = "swing --rig RIG -o RUN [OPTIONS]\n"
		 "swing --from FILE -o RUN [--angle-unit deg|rad] [--angle-column C]",
	.about = "Records a yaw/damping balance: the rig's angle, pitot and temperature\n"
		 "channels into a run file, showing angle and airspeed live and each release\n"
		 "as it happens (hold the model still at least the rig's release_threshold_deg\n"
		 "from rest, let go, let it settle; repeat). Ctrl-C stops and keeps the data;\n"
		 "a second Ctrl-C cancels. Analyse the run with 'aerodaq damping RUN'.\n"
		 "\n"
		 "With --from, reads a foreign CSV/TSV with a time column and an angle\n"
		 "column instead (a header 'time_s,angle_deg' needs no options) and writes\n"
		 "it as a run file.\n",
	.epilog = "Exit status: 0 recorded (also after one Ctrl-C), 1 cancelled or device\n"
		  "failure (the data up to it is kept), 2 bad rig, file or options.\n",
	.max_args = 0,
	.opts = CLI_TABLE(swing_opts),
	.groups = CLI_TABLE(swing_groups),
};

struct live {
	int quiet, tty, printed;
	double last_print;
	const struct rig *rig;
	int ch_pitot, ch_temp;
	double airspeed, temp_c;
	double last_air_s;
	/* live release detection on the status readings */
	double still[SWING_STILL_READINGS];
	unsigned n_still;
	int holding;
	unsigned releases;
	double threshold_deg;
};

/* Reads one channel in its physical unit outside the stream (may fail on hardware). */
static int read_phys(struct daq_device *dev, const struct rig_channel *ch, double *v)
{
	struct daq_channel_req req = daq_req_of_channel(ch);
	struct ad_error err = CLI_ERROR;
	double volts;

	if (daq_read_single(dev, &req, &volts, &err) < 0)
		return -1;
	*v = rig_channel_to_physical(ch, volts);
	return 0;
}

/* The hook: twice a second, the pitot and temperature for the live airspeed. */
static int live_hook(struct acq_iter *it, void *user, struct ad_error *err)
{
	struct live *lv = user;
	double q, T;

	(void)err;
	if (lv->ch_pitot < 0 || it->stream_s - lv->last_air_s < 0.5)
		return 0;
	lv->last_air_s = it->stream_s;
	if (read_phys(it->dev, &lv->rig->channels[lv->ch_pitot], &q) < 0) {
		lv->ch_pitot = -1;	/* not while streaming on this device */
		return 0;
	}
	T = lv->temp_c;
	if (lv->ch_temp >= 0 && read_phys(it->dev, &lv->rig->channels[lv->ch_temp], &T) == 0)
		lv->temp_c = T;
	lv->airspeed = q > 0 ? sqrt(2.0 * q * DAMPING_R_AIR_J_KGK * (lv->temp_c + DAMPING_KELVIN_AT_0C) /
				    DAMPING_ISA_PRESSURE_PA)
			     : 0;
	return 0;
}

static void show_status(const struct acq_status *st, void *user)
{
	struct live *lv = user;
	char air[32];
	double a = st->force_now;	/* the trigger channel: the angle, deg */
	int new_release = 0;

	/* hold: readings still, far enough from zero; release: it moves off */
	if (isfinite(a)) {
		memmove(lv->still, lv->still + 1, (SWING_STILL_READINGS - 1) * sizeof(double));
		lv->still[SWING_STILL_READINGS - 1] = a;
		if (lv->n_still < SWING_STILL_READINGS)
			lv->n_still++;
		if (lv->n_still == SWING_STILL_READINGS) {
			double lo = lv->still[0], hi = lv->still[0];
			for (unsigned i = 1; i < SWING_STILL_READINGS; i++) {
				lo = fmin(lo, lv->still[i]);
				hi = fmax(hi, lv->still[i]);
			}
			if (hi - lo < SWING_STILL_DEG && fabs(a) >= lv->threshold_deg)
				lv->holding = 1;
			else if (lv->holding && hi - lo >= SWING_STILL_DEG) {
				lv->holding = 0;
				lv->releases++;
				new_release = 1;
			}
		}
	}
	if (lv->quiet)
		return;
	if (lv->ch_pitot >= 0)
		snprintf(air, sizeof(air), "%6.2f m/s", lv->airspeed);
	else
		snprintf(air, sizeof(air), "%6s m/s", "-");
	if (lv->tty) {
		fprintf(stderr, "\rt=%8.2f s  angle %+7.2f %s  airspeed %s  %s releases %u ",
			st->elapsed_s, a, st->unit, air, lv->holding ? "HOLD" : "    ", lv->releases);
		if (new_release)
			fprintf(stderr, "\n");
		lv->printed = 1;
	} else {
		double now = ad_now_s();
		if (!new_release && now - lv->last_print < 1.0 && lv->printed)
			return;
		lv->last_print = now;
		lv->printed = 1;
		fprintf(stderr, "aerodaq swing: t=%.2f s angle %+.2f %s airspeed %s releases %u%s\n",
			st->elapsed_s, a, st->unit, air, lv->releases, new_release ? " (release)" : "");
	}
	fflush(stderr);
}

/* The angle series of path with the column and unit options (NULL: automatic). */
static int load_angle(const char *path, const char *angle_unit, const char *angle_col,
		      const char *time_col, const char *time_unit, struct series *s,
		      struct ad_error *err)
{
	struct series_opts so = { 0 };

	so.quantity = "angle";
	so.value_unit = angle_unit;
	so.value_col = angle_col;
	so.time_col = time_col;
	so.time_unit = time_unit;
	return series_load(path, &so, s, err);
}

/* After the run: the exact release count and times from the recorded file. */
static void report_releases(const char *path, double threshold_deg)
{
	struct series s;
	struct oscill_release_opts ro = { 0 };
	struct oscill_release *rel = NULL;
	struct ad_error err = CLI_ERROR;
	size_t n = 0;

	if (load_angle(path, NULL, NULL, NULL, NULL, &s, &err) < 0) {
		cli_warn("%s", err.msg);
		return;
	}
	ro.threshold_rad = threshold_deg / AD_DEG_PER_RAD;
	if (s.n > 1 && oscill_find_releases(s.v, s.n, s.rate_hz, &ro, &rel, &n, &err) == 0) {
		printf("releases: %zu", n);
		for (size_t k = 0; k < n; k++)
			printf("%s t=%.3f s from %+.2f deg", k ? "," : "", s.t_s[rel[k].release],
			       rel[k].hold_angle_rad * AD_DEG_PER_RAD);
		printf("\n");
		if (n == 0)
			printf("no release: hold the model still at least %.3g deg from rest, then let go\n",
			       threshold_deg);
	}
	free(rel);
	series_free(&s);
}

/* The series s as a run file with an angle channel; 0 or the exit status. */
static int write_run(const char *from, const char *out, int overwrite, const char *note,
		     const struct series *sp)
{
	const struct series s = *sp;
	struct runfile_writer *w = NULL;
	struct ad_error err = CLI_ERROR;
	struct runfile_column cols[2] = { { "time_s", 6 }, { "angle_deg", 5 } };
	static const struct runfile_channel angle_channel = {
		.name = "angle", .quantity = "angle", .unit = "deg", .column = "angle_deg",
		.have = RUNFILE_HAVE_QUANTITY | RUNFILE_HAVE_UNIT | RUNFILE_HAVE_COLUMN,
	};
	double *rows;
	double lsb = INFINITY;

	/* enough decimals for the finest time step and angle step of the source */
	for (size_t i = 1; i < s.n; i++) {
		double d = fabs(s.v[i] - s.v[i - 1]) * AD_DEG_PER_RAD;
		if (d > 0 && d < lsb)
			lsb = d;
	}
	cols[0].decimals = runfile_decimals_for(1.0 / s.rate_hz / 10.0);
	cols[1].decimals = runfile_decimals_for(isfinite(lsb) ? lsb / 10.0 : 1e-4);
	if (cols[1].decimals > 9)
		cols[1].decimals = 9;
	rows = malloc(2 * s.n * sizeof(*rows));
	if (!rows)
		return cli_fail(1, "out of memory");
	for (size_t i = 0; i < s.n; i++) {
		rows[2 * i] = s.t_s[i];
		rows[2 * i + 1] = s.v[i] * AD_DEG_PER_RAD;
	}
	if (runfile_create(out, overwrite, &w, &err) < 0) {
		free(rows);
		return cli_fail_err(&err);
	}
	runfile_meta(w, "rig_name", "imported balance record");
	runfile_meta(w, "source", "%s", from);
	runfile_meta(w, "source_column", "%s", s.value_column);
	runfile_meta(w, "rate_hz", "%.17g", s.rate_hz);
	if (note)
		runfile_meta(w, "notes", "%s", note);
	if (runfile_write_channel(w, &angle_channel, &err) < 0 ||
	    runfile_begin_data(w, 2, cols, &err) < 0 || runfile_write_rows(w, rows, s.n, &err) < 0) {
		runfile_abort(w);
		free(rows);
		return cli_fail_err(&err);
	}
	free(rows);
	if (runfile_finish(w, 1, NULL, &err) < 0)
		return cli_fail_err(&err);
	printf("run file: %s\n", out);
	printf("rows: %zu at %.6g Hz, t = %.4f .. %.4f s (from %s, column %s)\n", s.n, s.rate_hz,
	       s.t_s[0], s.t_s[s.n - 1], from, s.value_column);
	return 0;
}

/* --from: a foreign file (or run file) to a run file with an angle channel. */
static int convert(const struct swing_cli *c)
{
	struct ad_error err = CLI_ERROR;
	struct series s;
	int rc;

	if (load_angle(c->from, c->angle_unit, c->angle_col, c->time_col, c->time_unit, &s, &err))
		return cli_fail_err(&err);
	rc = write_run(c->from, c->acq.out_path, c->acq.overwrite, c->acq.note, &s);
	series_free(&s);
	return rc;
}

/* The rig's threshold for a release, deg. */
static double threshold_of(const struct rig *rig)
{
	return rig->balance.release_threshold_deg > 0 ? rig->balance.release_threshold_deg
						       : DAMPING_DEFAULT_THRESHOLD_DEG;
}

/* The live display's channels: angle (the acquisition's trigger channel), pitot, temperature. */
static int live_setup(const struct swing_cli *c, struct rig *rig, struct live *lv)
{
	int ch_angle = rig->balance.angle_channel[0] ? rig_find_channel(rig, rig->balance.angle_channel)
						     : rig_find_quantity(rig, "angle");

	if (ch_angle < 0)
		return cli_fail(2, "%s: no angle channel (a [channel] with quantity = angle, or [balance] angle_channel)",
				c->acq.rig_path);
	if (strcmp(rig->channels[ch_angle].unit, "deg") != 0 &&
	    strcmp(rig->channels[ch_angle].unit, "rad") != 0)
		return cli_fail(2, "%s: [channel %s] unit = %s: an angle is in deg or rad", c->acq.rig_path,
				rig->channels[ch_angle].name, rig->channels[ch_angle].unit);
	/* the live display follows the angle (the acquisition's "trigger channel") */
	ad_strlcpy(rig->trigger_channel, rig->channels[ch_angle].name, sizeof(rig->trigger_channel));
	lv->rig = rig;
	lv->quiet = c->acq.quiet;
	lv->ch_pitot = rig->balance.pitot_channel[0] ? rig_find_channel(rig, rig->balance.pitot_channel)
						     : rig_find_quantity(rig, "pressure");
	lv->ch_temp = rig->balance.temperature_channel[0]
			      ? rig_find_channel(rig, rig->balance.temperature_channel)
			      : rig_find_quantity(rig, "temperature");
	lv->temp_c = DAMPING_ISA_TEMP_K - DAMPING_KELVIN_AT_0C;
	lv->last_air_s = -1e9;
	lv->threshold_deg = threshold_of(rig);
	if (strcmp(rig->channels[ch_angle].unit, "rad") == 0)
		lv->threshold_deg /= AD_DEG_PER_RAD;
	return 0;
}

/* The acquisition with the live display, and the releases found after it. */
static int record(const struct swing_cli *c, struct rig *rig)
{
	struct acq_options o = { 0 };
	struct acq_result res;
	struct ad_error err = CLI_ERROR;
	struct live lv = { 0 };
	int rc;

	if ((rc = live_setup(c, rig, &lv)))
		return rc;
	acq_cli_options(&c->acq, rig, &o);
	o.hook = live_hook;
	o.hook_user = &lv;
	lv.tty = isatty(STDERR_FILENO);
	o.status = show_status;
	o.status_user = &lv;
	o.stop_requests = acq_cli_signals_install();

	rc = acq_run(&o, &res, &err);
	if (lv.tty && lv.printed && !lv.quiet)
		fputc('\n', stderr);
	acq_cli_signals_restore();
	rc = acq_cli_end(rc, &res, &err, o.out_path, 0);
	if (res.finished)
		report_releases(o.out_path, threshold_of(rig));
	return rc;
}

int cmd_swing(int argc, char **argv)
{
	struct swing_cli c = { 0 };
	struct cli_parsed p;
	struct rig *rig;
	int rc;

	if ((rc = cli_parse(&spec_swing, argc, argv, &c, &p)))
		return rc;
	cli_parsed_free(&p);
	if (c.from) {
		if (c.acq.device)
			return cli_usage("--from converts a file: --rig and --device do not apply");
		if ((rc = convert(&c)))
			return rc;
		report_releases(c.acq.out_path, DAMPING_DEFAULT_THRESHOLD_DEG);
		return 0;
	}
	if (!c.acq.rig_path)
		return cli_usage("--rig RIG is required (or --from FILE)");
	if ((rc = cli_rig_load(c.acq.rig_path, &rig)))
		return rc;
	rc = record(&c, rig);
	free(rig);
	return rc;
}

AD_COMMAND(swing, "record balance releases (angle, pitot, temperature) into a run file");
