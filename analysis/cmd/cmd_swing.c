/*
 * cmd_swing.c - `aerodaq swing --rig R -o RUN`: balance acquisition
 * (angle, pitot and temperature channels) through the acquisition library
 * (daq/acquire.h), with a live display of angle and airspeed and the
 * releases as they happen; or `--from FILE` to turn a foreign CSV/TSV
 * with time and angle columns into a run file. docs/balance.md.
 */
#include <getopt.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "analysis/oscill.h"
#include "analysis/cmd/cli.h"
#include "common/log.h"
#include "common/util.h"
#include "analysis/cmd/cmd_acq.h"
#include "daq/acquire.h"
#include "daq/wiring.h"
#include "common/format/rig.h"
#include "common/format/runfile.h"
#include "common/format/series.h"

#define RAD2DEG (180.0 / AD_PI)
/* Live display: dry air, ISO 2533 (the analysis uses the same). */
#define SWING_R_AIR 287.05287
#define SWING_P_PA 101325.0
/* A hold seen live: this many status readings within SWING_STILL_DEG. */
#define SWING_STILL_READINGS 4
#define SWING_STILL_DEG 0.2

int cmd_swing(int argc, char **argv);
void help_swing(FILE *out);

void help_swing(FILE *out)
{
	fprintf(out,
		"Usage: aerodaq swing --rig RIG -o RUN [OPTIONS]\n"
		"       aerodaq swing --from FILE -o RUN [--angle-unit deg|rad] [--angle-column C]\n"
		"\n"
		"Records a yaw/damping balance: the rig's angle, pitot and temperature\n"
		"channels into a run file, showing angle and airspeed live and each release\n"
		"as it happens (hold the model still at least the rig's release_threshold_deg\n"
		"from rest, let go, let it settle; repeat). Ctrl-C stops and keeps the data;\n"
		"a second Ctrl-C cancels. Analyse the run with 'aerodaq damping RUN'.\n"
		"\n"
		"With --from, reads a foreign CSV/TSV with a time column and an angle\n"
		"column instead (a header 'time_s,angle_deg' needs no options) and writes\n"
		"it as a run file.\n"
		"\n"
		"Options:\n"
		"  -r, --rig RIG          rig file with [channel] and [balance] sections\n"
		"  -o, --output RUN       run file to write (not overwritten without -f)\n"
		"  -f, --force            overwrite RUN\n"
		"  -d, --device URI       device overriding the rig's\n"
		"  -D, --duration S       stop after S seconds (default: the rig's max_duration_s)\n"
		"  -n, --note TEXT        a note in the run file\n"
		"  -q, --quiet            no live display\n"
		"      --from FILE        convert a foreign file instead of acquiring\n"
		"      --angle-unit U     deg or rad (foreign file)\n"
		"      --angle-column C, --time-column C, --time-unit s|ms|us\n");
}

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
	lv->airspeed = q > 0 ? sqrt(2.0 * q * SWING_R_AIR * (lv->temp_c + AD_ZERO_C_K) / SWING_P_PA) : 0;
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

/* After the run: the exact release count and times from the recorded file. */
static void report_releases(const char *path, double threshold_deg, const char *angle_unit,
			    const char *angle_col, const char *time_col, const char *time_unit)
{
	struct series s;
	struct series_opts so = { 0 };
	struct oscill_release_opts ro = { 0 };
	struct oscill_release *rel = NULL;
	struct ad_error err = CLI_ERROR;
	size_t n = 0;

	so.quantity = "angle";
	so.value_unit = angle_unit;
	so.value_col = angle_col;
	so.time_col = time_col;
	so.time_unit = time_unit;
	if (series_load(path, &so, &s, &err) < 0) {
		cli_warn("%s", err.msg);
		return;
	}
	ro.threshold_rad = threshold_deg / RAD2DEG;
	if (s.n > 1 && oscill_find_releases(s.v, s.n, s.rate_hz, &ro, &rel, &n, &err) == 0) {
		printf("releases: %zu", n);
		for (size_t k = 0; k < n; k++)
			printf("%s t=%.3f s from %+.2f deg", k ? "," : "", s.t_s[rel[k].release],
			       rel[k].hold_angle_rad * RAD2DEG);
		printf("\n");
		if (n == 0)
			printf("no release: hold the model still at least %.3g deg from rest, then let go\n",
			       threshold_deg);
	}
	free(rel);
	series_free(&s);
}

/* --from: a foreign file (or run file) to a run file with an angle channel. */
static int convert(const char *from, const char *out, int overwrite, const char *angle_unit,
		   const char *angle_col, const char *time_col, const char *time_unit,
		   const char *note)
{
	struct series s;
	struct series_opts so = { 0 };
	struct runfile_writer *w = NULL;
	struct ad_error err = CLI_ERROR;
	struct runfile_column cols[2] = { { "time_s", 6 }, { "angle_deg", 5 } };
	static const struct runfile_channel angle_channel = {
		.name = "angle", .quantity = "angle", .unit = "deg", .column = "angle_deg",
		.have = RUNFILE_HAVE_QUANTITY | RUNFILE_HAVE_UNIT | RUNFILE_HAVE_COLUMN,
	};
	double *rows;
	double lsb = INFINITY;

	so.quantity = "angle";
	so.value_unit = angle_unit;
	so.value_col = angle_col;
	so.time_col = time_col;
	so.time_unit = time_unit;
	if (series_load(from, &so, &s, &err) < 0)
		cli_die_err(&err);
	/* enough decimals for the finest time step and angle step of the source */
	for (size_t i = 1; i < s.n; i++) {
		double d = fabs(s.v[i] - s.v[i - 1]) * RAD2DEG;
		if (d > 0 && d < lsb)
			lsb = d;
	}
	cols[0].decimals = runfile_decimals_for(1.0 / s.rate_hz / 10.0);
	cols[1].decimals = runfile_decimals_for(isfinite(lsb) ? lsb / 10.0 : 1e-4);
	if (cols[1].decimals > 9)
		cols[1].decimals = 9;
	rows = malloc(2 * s.n * sizeof(*rows));
	if (!rows)
		cli_die(1, "out of memory");
	for (size_t i = 0; i < s.n; i++) {
		rows[2 * i] = s.t_s[i];
		rows[2 * i + 1] = s.v[i] * RAD2DEG;
	}
	if (runfile_create(out, overwrite, &w, &err) < 0)
		cli_die_err(&err);
	runfile_meta(w, "rig_name", "imported balance record");
	runfile_meta(w, "source", "%s", from);
	runfile_meta(w, "source_column", "%s", s.value_column);
	runfile_meta(w, "rate_hz", "%.17g", s.rate_hz);
	if (note)
		runfile_meta(w, "notes", "%s", note);
	if (runfile_write_channel(w, &angle_channel, &err) < 0 ||
	    runfile_begin_data(w, 2, cols, &err) < 0 || runfile_write_rows(w, rows, s.n, &err) < 0) {
		runfile_abort(w);
		cli_die_err(&err);
	}
	if (runfile_finish(w, 1, NULL, &err) < 0)
		cli_die_err(&err);
	printf("run file: %s\n", out);
	printf("rows: %zu at %.6g Hz, t = %.4f .. %.4f s (from %s, column %s)\n", s.n, s.rate_hz,
	       s.t_s[0], s.t_s[s.n - 1], from, s.value_column);
	free(rows);
	series_free(&s);
	return 0;
}

int cmd_swing(int argc, char **argv)
{
	enum { O_FROM = 256, O_AUNIT, O_ACOL, O_TCOL, O_TUNIT };
	static const struct option longopts[] = {
		{ "rig", required_argument, NULL, 'r' },
		{ "output", required_argument, NULL, 'o' },
		{ "force", no_argument, NULL, 'f' },
		{ "device", required_argument, NULL, 'd' },
		{ "duration", required_argument, NULL, 'D' },
		{ "note", required_argument, NULL, 'n' },
		{ "quiet", no_argument, NULL, 'q' },
		{ "from", required_argument, NULL, O_FROM },
		{ "angle-unit", required_argument, NULL, O_AUNIT },
		{ "angle-column", required_argument, NULL, O_ACOL },
		{ "time-column", required_argument, NULL, O_TCOL },
		{ "time-unit", required_argument, NULL, O_TUNIT },
		{ NULL, 0, NULL, 0 },
	};
	struct acq_options o = { 0 };
	struct acq_result res;
	struct ad_error err = CLI_ERROR;
	struct rig *rig = NULL;
	struct live lv = { 0 };
	const char *rig_path = NULL, *from = NULL, *aunit = NULL, *acol = NULL, *tcol = NULL,
		   *tunit = NULL;
	int c, rc, ch_angle;
	double threshold_deg;

	o.status_interval_s = 0.1;
	while ((c = getopt_long(argc, argv, "r:o:fd:D:n:q", longopts, NULL)) != -1) {
		switch (c) {
		case 'r': rig_path = optarg; break;
		case 'o': o.out_path = optarg; break;
		case 'f': o.overwrite = 1; break;
		case 'd': o.device = optarg; break;
		case 'D': o.duration_s = cli_double("--duration", optarg, 1e-3, 86400 * 7); break;
		case 'n': o.note = optarg; break;
		case 'q': lv.quiet = 1; break;
		case O_FROM: from = optarg; break;
		case O_AUNIT:
			if (strcmp(optarg, "deg") != 0 && strcmp(optarg, "rad") != 0)
				cli_usage_error("--angle-unit: expected deg or rad, got '%s'", optarg);
			aunit = optarg;
			break;
		case O_ACOL: acol = optarg; break;
		case O_TCOL: tcol = optarg; break;
		case O_TUNIT: tunit = optarg; break;
		default: cli_usage_error("unknown option");
		}
	}
	if (optind < argc)
		cli_usage_error("unexpected argument '%s'", argv[optind]);
	if (!o.out_path)
		cli_usage_error("-o RUN is required");
	cli_install_log(0);
	if (from) {
		if (rig_path || o.device)
			cli_usage_error("--from converts a file: --rig and --device do not apply");
		convert(from, o.out_path, o.overwrite, aunit, acol, tcol, tunit, o.note);
		report_releases(o.out_path, 3.0, NULL, NULL, NULL, NULL);
		return 0;
	}
	if (!rig_path)
		cli_usage_error("--rig RIG is required (or --from FILE)");

	rig = calloc(1, sizeof(*rig));
	if (!rig)
		cli_die(1, "out of memory");
	if (rig_load(rig_path, rig, &err) < 0)
		cli_die_err(&err);
	ch_angle = rig->balance.angle_channel[0] ? rig_find_channel(rig, rig->balance.angle_channel)
						 : rig_find_quantity(rig, "angle");
	if (ch_angle < 0)
		cli_die(2, "%s: no angle channel (a [channel] with quantity = angle, or [balance] angle_channel)",
			rig_path);
	if (strcmp(rig->channels[ch_angle].unit, "deg") != 0 &&
	    strcmp(rig->channels[ch_angle].unit, "rad") != 0)
		cli_die(2, "%s: [channel %s] unit = %s: an angle is in deg or rad", rig_path,
			rig->channels[ch_angle].name, rig->channels[ch_angle].unit);
	/* the live display follows the angle (the acquisition's "trigger channel") */
	ad_strlcpy(rig->trigger_channel, rig->channels[ch_angle].name, sizeof(rig->trigger_channel));
	lv.rig = rig;
	lv.ch_pitot = rig->balance.pitot_channel[0] ? rig_find_channel(rig, rig->balance.pitot_channel)
						    : rig_find_quantity(rig, "pressure");
	lv.ch_temp = rig->balance.temperature_channel[0]
			     ? rig_find_channel(rig, rig->balance.temperature_channel)
			     : rig_find_quantity(rig, "temperature");
	lv.temp_c = 15.0;
	lv.last_air_s = -1e9;
	lv.threshold_deg = rig->balance.release_threshold_deg > 0 ? rig->balance.release_threshold_deg : 3.0;
	if (strcmp(rig->channels[ch_angle].unit, "rad") == 0)
		lv.threshold_deg /= RAD2DEG;
	o.rig = rig;
	o.hook = live_hook;
	o.hook_user = &lv;

	lv.tty = isatty(STDERR_FILENO);
	o.status = show_status;
	o.status_user = &lv;
	acq_cli_signals_install();

	rc = acq_run(&o, &res, &err);
	if (lv.tty && lv.printed && !lv.quiet)
		fputc('\n', stderr);
	acq_cli_signals_restore();
	threshold_deg = rig->balance.release_threshold_deg > 0 ? rig->balance.release_threshold_deg
							      : 3.0;
	free(rig);
	acq_cli_die_if_unfinished(rc, &res, &err);
	acq_cli_print_result(o.out_path, &res, 0);
	report_releases(o.out_path, threshold_deg, NULL, NULL, NULL, NULL);
	return acq_cli_exit_status(rc, &res, &err, o.out_path);
}

AD_COMMAND(swing, "record balance releases (angle, pitot, temperature) into a run file");
