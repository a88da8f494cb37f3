/*
 * cmd_calibrate.c - `aerodaq calibrate`: the load-cell calibration from
 * known masses, fitted by least squares (analysis/calib.h: force = m g0
 * against the channel's reading in volts) and written into the rig file's
 * channel section (rig_update_calibration keeps every other line). Manual:
 * docs/man/aerodaq-calibrate.1; how-to: docs/static-fire.md.
 */
#include <math.h>
#include <poll.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "analysis/calib.h"
#include "analysis/cmd/cli.h"
#include "common/format/rig.h"
#include "common/log.h"
#include "common/util.h"
#include "daq/device.h"
#include "daq/wiring.h"

int cmd_calibrate(int argc, char **argv);

struct calibrate_cli {
	const char *rig_path, *chan_name, *points, *points_file, *device, *date;
	double window_s, settle_s;
	int dry, json;
};

/* "YYYY-MM-DD" */
static int parse_date(const char *value, void *target, char *expected, size_t size)
{
	int y, mo, d;
	char extra;

	if (sscanf(value, "%4d-%2d-%2d%c", &y, &mo, &d, &extra) != 3 || mo < 1 || mo > 12 ||
	    d < 1 || d > 31 || strlen(value) != 10) {
		snprintf(expected, size, "YYYY-MM-DD");
		return -1;
	}
	*(const char **)target = value;
	return 0;
}

#define OFF(f) offsetof(struct calibrate_cli, f)

static const struct cli_opt calibrate_opts[] = {
	{ .name = "rig", .short_name = 'r', .type = CLI_STRING, .off = OFF(rig_path), .arg = "RIG",
	  .flags = CLI_REQUIRED, .help = "rig file" },
	{ .name = "channel", .short_name = 'c', .type = CLI_STRING, .off = OFF(chan_name),
	  .arg = "NAME", .flags = CLI_REQUIRED, .help = "channel to calibrate (a force channel)" },
	{ .name = "points", .short_name = 'p', .type = CLI_STRING, .off = OFF(points),
	  .arg = "LIST", .group = 1, .help = "\"kg:V,kg:V,...\" instead of measuring" },
	{ .name = "points-file", .short_name = 'P', .type = CLI_STRING, .off = OFF(points_file),
	  .arg = "FILE", .group = 1, .help = "one \"kg V\" pair per line ('#' comments)" },
	{ .name = "window-s", .short_name = 'w', .type = CLI_NUMBER, .unit = "s", .min = 1e-3,
	  .max = 3600, .def = "1", .off = OFF(window_s), .arg = "S", .help = "averaging window",
	  .alias = { { "window" } } },
	{ .name = "settle-s", .short_name = 's', .type = CLI_NUMBER, .unit = "s", .min = 0,
	  .max = 3600, .def = "1", .off = OFF(settle_s), .arg = "S",
	  .help = "wait after placing a mass", .alias = { { "settle" } } },
	{ .name = "device", .short_name = 'd', .type = CLI_STRING, .off = OFF(device), .arg = "URI",
	  .help = "use this device instead of the rig's" },
	{ .name = "date", .type = CLI_CUSTOM, .parse = parse_date, .off = OFF(date),
	  .arg = "YYYY-MM-DD", .help = "calibration date (default: today, UTC)" },
	{ .name = "dry-run", .short_name = 'n', .type = CLI_FLAG, .off = OFF(dry),
	  .help = "fit and print, do not write the rig file" },
	{ .name = "json", .short_name = 'j', .type = CLI_FLAG, .off = OFF(json),
	  .help = "print one JSON object instead of the table" },
};

static const struct cli_spec spec_calibrate = {
	.name = "calibrate",
	.usage = "calibrate --rig RIG --channel NAME [OPTIONS]",
	.about = "Fits the channel's calibration from known masses: force = m * g0\n"
		 "(g0 = 9.80665 m/s^2) against the reading in volts, by least squares;\n"
		 "prints slope, offset, the residual of every point and the slope's\n"
		 "standard uncertainty, and writes cal_slope, cal_offset, cal_date and\n"
		 "cal_uncertainty into the rig file's [channel NAME] section (every other\n"
		 "line of the file stays as it was).\n"
		 "\n"
		 "Interactive (default): for each mass, place it on the cell, type its mass\n"
		 "in kg (or 'done'); the reading is averaged over --window-s seconds after\n"
		 "--settle-s seconds. On a terminal the live reading is shown while waiting.\n"
		 "On the simulated stand the typed mass is placed on the simulated cell.\n",
	.epilog = "Exit status: 0 ok, 1 failure (device, file), 2 bad input.\n",
	.max_args = 0,
	.opts = CLI_TABLE(calibrate_opts),
};

struct meter {
	struct daq_device *dev;
	struct daq_channel_req req;
	struct daq_channel_info info;
	double rate;
	uint32_t *buf;
	size_t buf_scans;
};

/* One continuous stream configuration for the whole session. */
static int meter_configure(struct meter *m, struct ad_error *err)
{
	struct daq_stream_config cfg = { 0 };
	int rc;

	cfg.rate_hz = m->rate;
	cfg.n_channels = 1;
	cfg.channels = &m->req;
	if ((rc = daq_stream_configure(m->dev, &cfg, err)) ||
	    (rc = daq_channel_info(m->dev, 0, &m->info)))
		return rc;
	m->rate = daq_rate_hz(m->dev);
	return 0;
}

/*
 * Averages the channel over window_s after discarding settle_s: the
 * stream runs only while measuring (no overrun while the user types), and
 * the device's state, its zero drift included, goes on between points as
 * on a real bench.
 */
static int meter_measure(struct meter *m, double settle_s, double window_s, double *mean,
			 double *sd, struct ad_error *err)
{
	uint64_t skip, want, got = 0, used = 0;
	double sum = 0, sum2 = 0;
	int rc;

	skip = (uint64_t)llround(settle_s * m->rate);
	want = (uint64_t)llround(window_s * m->rate);
	if (want < 1)
		want = 1;
	if ((rc = daq_stream_start(m->dev, err)))
		return rc;
	while (got < skip + want) {
		uint64_t left = skip + want - got;
		long r = daq_stream_read(m->dev, m->buf, left < m->buf_scans ? (size_t)left : m->buf_scans,
					 1000, err);
		if (r == AD_ERR_AGAIN)
			continue;
		if (r < 0) {
			daq_stream_stop(m->dev);
			return (int)r;
		}
		if (r == 0)
			break;
		for (long i = 0; i < r; i++, got++) {
			if (got < skip)
				continue;
			double v = daq_raw_to_range(&m->info.conv, m->buf[i]);
			sum += v;
			sum2 += v * v;
			used++;
		}
	}
	daq_stream_stop(m->dev);
	if (used == 0)
		return ad_error_set(err, AD_ERR_DEVICE, "the device delivered no data");
	*mean = sum / (double)used;
	double var = sum2 / (double)used - *mean * *mean;
	*sd = var > 0 ? sqrt(var) : 0.0;
	return 0;
}

/*
 * Waits for a line on stdin; on a terminal the live reading is refreshed
 * (0.2 s averages) while the user types.
 */
static char *read_mass_line(struct meter *m, int live, char *line, size_t size,
			    struct ad_error *err)
{
	if (!live) {
		fprintf(stderr, "mass on the cell in kg (or 'done'): ");
		fflush(stderr);
		return fgets(line, (int)size, stdin);
	}
	for (;;) {
		struct pollfd pfd = { STDIN_FILENO, POLLIN, 0 };
		double mean, sd;
		if (meter_measure(m, 0.0, 0.2, &mean, &sd, err) == 0)
			fprintf(stderr, "\r  live: %+.6f V   mass on the cell in kg (or 'done'): ", mean);
		fflush(stderr);
		if (poll(&pfd, 1, 0) > 0) {
			char *r = fgets(line, (int)size, stdin);
			return r;
		}
	}
}

static void today_utc(char *buf, size_t size)
{
	time_t now = time(NULL);
	struct tm tm;

	gmtime_r(&now, &tm);
	strftime(buf, size, "%Y-%m-%d", &tm);
}

/*
 * The points measured on the device: the user places each mass and types
 * it; 0 or the exit status after the message.
 */
static int measure_points(const struct calibrate_cli *o, const struct rig *rig,
			  const struct rig_channel *ch, struct calib_point *pts, size_t *n)
{
	struct meter m = { 0 };
	struct ad_error err = CLI_ERROR;
	const char *uri = o->device ? o->device : rig->device;
	int live = isatty(STDIN_FILENO) && isatty(STDERR_FILENO), rc = 0;
	int is_sim;
	char line[256];

	if (daq_open(uri, &m.dev, &err)) {
		ad_error_prefix(&err, "%s: %s = %s", o->rig_path, o->device ? "--device" : "[rig] device",
				uri);
		return cli_fail(2, "%s", err.msg);
	}
	is_sim = strcmp(daq_backend(m.dev), "sim") == 0;
	m.req = daq_req_of_channel(ch);
	m.rate = rig->rate_hz;
	m.buf_scans = 65536;
	m.buf = malloc(m.buf_scans * sizeof(uint32_t));
	if (!m.buf)
		rc = cli_fail(1, "out of memory");
	else if (meter_configure(&m, &err)) {
		ad_error_prefix(&err, "%s", o->rig_path);
		rc = cli_fail(2, "%s", err.msg);
	}
	if (!rc)
		fprintf(stderr,
			"Calibrating [channel %s] of %s on %s.\n"
			"Place each known mass on the cell, then type its mass in kg; start with 0\n"
			"(nothing on the cell); type 'done' when finished.%s\n",
			ch->name, o->rig_path, uri,
			is_sim ? " (simulated stand: the typed mass is placed on the cell)" : "");
	while (!rc) {
		double mass, mean, sd;
		char *l = read_mass_line(&m, live, line, sizeof(line), &err);
		if (live || !isatty(STDIN_FILENO))
			fputc('\n', stderr);
		if (!l)
			break;
		ad_strtrim(line);
		if (!line[0])
			continue;
		if (strcmp(line, "done") == 0 || strcmp(line, "q") == 0)
			break;
		if (ad_parse_double(line, &mass) || mass < 0 || mass > 1e5) {
			fprintf(stderr, "  expected a mass in kg (0 .. 100000) or 'done', got '%s'\n", line);
			if (!live && !isatty(STDIN_FILENO))
				rc = cli_fail(2, "stdin: expected a mass in kg or 'done', got '%s'", line);
			continue;
		}
		if (*n == CALIB_MAX_POINTS) {
			rc = cli_fail(2, "more than %d points", CALIB_MAX_POINTS);
			break;
		}
		if (is_sim && daq_sim_set_load_kg(m.dev, mass, &err)) {
			rc = cli_fail_err(&err);
			break;
		}
		if (meter_measure(&m, o->settle_s, o->window_s, &mean, &sd, &err)) {
			ad_error_prefix(&err, "%s: [channel %s]", o->rig_path, ch->name);
			rc = cli_fail_err(&err);
			break;
		}
		pts[*n].mass_kg = mass;
		pts[*n].volts = mean;
		pts[*n].sd_v = sd;
		(*n)++;
		fprintf(stderr, "  %.6g kg: %+.7f V (sd %.2g V over %.3g s)\n", mass, mean, sd,
			o->window_s);
	}
	daq_close(m.dev);
	free(m.buf);
	return rc;
}

/* The [channel NAME] to calibrate and the newtons in its unit; 0 or the exit status. */
static int force_channel(const struct calibrate_cli *o, const struct rig *rig, int *idx,
			 double *unit_n)
{
	const struct rig_channel *ch;

	*idx = rig_find_channel(rig, o->chan_name);
	if (*idx < 0) {
		char list[512] = "";
		for (size_t i = 0; i < rig->n_channels; i++) {
			size_t l = strlen(list);
			snprintf(list + l, sizeof(list) - l, "%s%s", i ? ", " : "", rig->channels[i].name);
		}
		return cli_fail(2, "%s: --channel %s: no [channel %s] section (channels: %s)",
				o->rig_path, o->chan_name, o->chan_name, list);
	}
	ch = &rig->channels[*idx];
	if (ad_force_unit_factor(ch->unit, unit_n) != 0)
		return cli_fail(2, "%s:%d: [channel %s] unit = %s: calibrate fits force from known masses, so the unit must be N, kN, lbf, kgf or gf",
				o->rig_path, ch->line, ch->name, ch->unit);
	return 0;
}

/* The points: --points, --points-file, or measured; 0 or the exit status. */
static int get_points(const struct calibrate_cli *o, const struct rig *rig,
		      const struct rig_channel *ch, struct calib_point *pts, size_t *n)
{
	struct ad_error err = CLI_ERROR;

	*n = 0;
	if (o->points) {
		if (calib_points_parse(o->points, pts, n, &err)) {
			ad_error_prefix(&err, "--points");
			return cli_fail_err(&err);
		}
		return 0;
	}
	if (o->points_file)
		return calib_points_read(o->points_file, pts, n, &err) ? cli_fail_err(&err) : 0;
	return measure_points(o, rig, ch, pts, n);
}

static int print_json(const struct calibrate_cli *o, const struct rig_channel *ch, double unit_n,
		      const struct calib_point *pts, size_t n, const struct calib_fit *fit)
{
	cJSON *j = cJSON_CreateObject(), *arr = cJSON_CreateArray();

	cJSON_AddStringToObject(j, "rig", o->rig_path);
	cJSON_AddStringToObject(j, "channel", ch->name);
	cJSON_AddStringToObject(j, "unit", ch->unit);
	cJSON_AddNumberToObject(j, "g0_mps2", AD_G0);
	cJSON_AddNumberToObject(j, "slope", fit->slope);
	cJSON_AddNumberToObject(j, "offset", fit->offset);
	cJSON_AddNumberToObject(j, "slope_uncertainty", fit->u_slope);
	cJSON_AddNumberToObject(j, "offset_uncertainty", fit->u_offset);
	cJSON_AddNumberToObject(j, "residual_sd", fit->s_resid);
	for (size_t i = 0; i < n; i++) {
		cJSON *p = cJSON_CreateObject();
		cJSON_AddNumberToObject(p, "mass_kg", pts[i].mass_kg);
		cJSON_AddNumberToObject(p, "reading_v", pts[i].volts);
		cJSON_AddNumberToObject(p, "force", pts[i].mass_kg * AD_G0 / unit_n);
		cJSON_AddNumberToObject(p, "residual", fit->resid[i]);
		cJSON_AddItemToArray(arr, p);
	}
	cJSON_AddItemToObject(j, "points", arr);
	cJSON_AddStringToObject(j, "cal_date", o->date);
	cJSON_AddBoolToObject(j, "written", !o->dry);
	return cli_json_print(j, 0);
}

static void print_text(const struct calibrate_cli *o, const struct rig_channel *ch, double unit_n,
		       const struct calib_point *pts, size_t n, const struct calib_fit *fit)
{
	printf("calibration of [channel %s] in %s: %zu points, force = mass * %.5f m/s^2\n",
	       ch->name, o->rig_path, n, AD_G0);
	printf("  %10s  %14s  %14s  %14s\n", "mass_kg", "reading_V", "force_", "residual_");
	for (size_t i = 0; i < n; i++)
		printf("  %10.6g  %14.8f  %14.6f  %14.6f\n", pts[i].mass_kg, pts[i].volts,
		       pts[i].mass_kg * AD_G0 / unit_n, fit->resid[i]);
	printf("  (force and residual in %s)\n", ch->unit);
	printf("slope: %.9g %s/V\n", fit->slope, ch->unit);
	printf("offset: %.6g %s\n", fit->offset, ch->unit);
	if (n > 2)
		printf("slope standard uncertainty: %.3g %s/V (%.3g %%)\n", fit->u_slope, ch->unit,
		       100.0 * fit->u_slope / fabs(fit->slope));
	else
		printf("slope standard uncertainty: unknown with 2 points (written as 0)\n");
	printf("residual standard deviation: %.3g %s\n", fit->s_resid, ch->unit);
	if (o->dry)
		printf("dry run: %s not changed\n", o->rig_path);
	else
		printf("written: %s [channel %s] cal_slope, cal_offset, cal_date = %s, cal_uncertainty\n",
		       o->rig_path, ch->name, o->date);
}

/* The fit into the rig file (unless --dry-run) and the report; 0 or the exit status. */
static int calibrate(const struct calibrate_cli *o, const struct rig *rig)
{
	struct calib_point pts[CALIB_MAX_POINTS];
	struct calib_fit fit;
	struct ad_error err = CLI_ERROR;
	struct rig_channel cal;
	double unit_n;
	size_t n = 0;
	int idx, rc;

	if ((rc = force_channel(o, rig, &idx, &unit_n)) ||
	    (rc = get_points(o, rig, &rig->channels[idx], pts, &n)))
		return rc;
	if (calib_fit_line(pts, n, unit_n, &fit, &err))
		return cli_fail_err(&err);
	cal = rig->channels[idx];
	cal.cal_order = 1;
	memset(cal.cal_poly, 0, sizeof(cal.cal_poly));
	cal.cal_poly[0] = fit.offset;
	cal.cal_poly[1] = fit.slope;
	cal.cal_uncertainty = fit.u_slope;
	ad_strlcpy(cal.cal_date, o->date, sizeof(cal.cal_date));
	if (!o->dry && rig_update_calibration(o->rig_path, cal.name, &cal, &err))
		return cli_fail_err(&err);
	if (o->json)
		return print_json(o, &rig->channels[idx], unit_n, pts, n, &fit);
	print_text(o, &rig->channels[idx], unit_n, pts, n, &fit);
	return 0;
}

int cmd_calibrate(int argc, char **argv)
{
	struct calibrate_cli o = { 0 };
	struct cli_parsed p;
	struct rig *rig;
	char date_buf[32];
	int rc;

	if ((rc = cli_parse(&spec_calibrate, argc, argv, &o, &p)))
		return rc;
	cli_parsed_free(&p);
	if (!o.date) {
		today_utc(date_buf, sizeof(date_buf));
		o.date = date_buf;
	}
	if ((rc = cli_rig_load(o.rig_path, &rig)))
		return rc;
	rc = calibrate(&o, rig);
	free(rig);
	return rc;
}

AD_COMMAND(calibrate, "fit a load-cell calibration from known masses into the rig file");
