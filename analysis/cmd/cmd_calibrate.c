/*
 * cmd_calibrate.c - `aerodaq calibrate`: the load-cell calibration from
 * known masses, fitted by least squares (force = m g0 against the
 * channel's reading in volts) and written into the rig file's channel
 * section (rig_update_calibration keeps every other line). Manual:
 * docs/man/aerodaq-calibrate.1; how-to: docs/static-fire.md.
 */
#include <cjson/cJSON.h>
#include <ctype.h>
#include <errno.h>
#include <getopt.h>
#include <gsl/gsl_fit.h>
#include <math.h>
#include <poll.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "analysis/cmd/cli.h"
#include "common/infile.h"
#include "common/log.h"
#include "common/util.h"
#include "daq/device.h"
#include "daq/wiring.h"
#include "common/format/rig.h"

int cmd_calibrate(int argc, char **argv);
void help_calibrate(FILE *out);

#define CAL_MAX_POINTS 256
/* A points file is a few lines; a larger input is not one. */
#define CAL_POINTS_FILE_MAX ((size_t)1 << 20)

void help_calibrate(FILE *out)
{
	fprintf(out,
		"Usage: aerodaq calibrate --rig RIG --channel NAME [options]\n"
		"\n"
		"Fits the channel's calibration from known masses: force = m * g0\n"
		"(g0 = 9.80665 m/s^2) against the reading in volts, by least squares;\n"
		"prints slope, offset, the residual of every point and the slope's\n"
		"standard uncertainty, and writes cal_slope, cal_offset, cal_date and\n"
		"cal_uncertainty into the rig file's [channel NAME] section (every other\n"
		"line of the file stays as it was).\n"
		"\n"
		"Interactive (default): for each mass, place it on the cell, type its mass\n"
		"in kg (or 'done'); the reading is averaged over --window seconds after\n"
		"--settle seconds. On a terminal the live reading is shown while waiting.\n"
		"On the simulated stand the typed mass is placed on the simulated cell.\n"
		"\n"
		"  -r, --rig RIG           rig file\n"
		"  -c, --channel NAME      channel to calibrate (a force channel)\n"
		"  -p, --points LIST       \"kg:V,kg:V,...\" instead of measuring\n"
		"  -P, --points-file FILE  one \"kg V\" pair per line ('#' comments)\n"
		"  -w, --window S          averaging window, s (default 1)\n"
		"  -s, --settle S          wait after placing a mass, s (default 1)\n"
		"  -d, --device URI        use this device instead of the rig's\n"
		"      --date YYYY-MM-DD   calibration date (default: today, UTC)\n"
		"  -n, --dry-run           fit and print, do not write the rig file\n"
		"      --json              print one JSON object instead of the table\n");
}

struct cal_point {
	double mass_kg;
	double volts;
	double sd_v;	/* scatter of the samples averaged (measured points) */
};

struct cal_fit {
	double slope, offset;	/* unit per V, unit */
	double u_slope, u_offset;
	double s_resid;		/* residual standard deviation, unit */
	double resid[CAL_MAX_POINTS];
};

/*
 * Ordinary least squares y = offset + slope x (gsl_fit_linear). The
 * covariance GSL returns is estimated from the residual scatter,
 * s^2 = sum r^2 / (n - 2), so u(slope) = s / sqrt(sum (x - xbar)^2)
 * (e.g. Taylor, An Introduction to Error Analysis, 2nd ed., eq. 8.17).
 */
static int cal_fit_points(const struct cal_point *p, size_t n, double unit_n,
			  struct cal_fit *f, struct ad_error *err)
{
	double x[CAL_MAX_POINTS], y[CAL_MAX_POINTS], c00, c01, c11, sumsq;

	if (n < 2)
		return ad_error_set(err, AD_ERR_ARG, "a calibration needs at least 2 points, got %zu", n);
	for (size_t i = 0; i < n; i++) {
		x[i] = p[i].volts;
		y[i] = p[i].mass_kg * AD_G0 / unit_n;
	}
	int distinct = 0;
	for (size_t i = 1; i < n; i++)
		if (x[i] != x[0])
			distinct = 1;
	if (!distinct)
		return ad_error_set(err, AD_ERR_NUMERIC,
				    "every point reads the same %.9g V: the slope is undetermined (is the cell connected?)",
				    x[0]);
	gsl_fit_linear(x, 1, y, 1, n, &f->offset, &f->slope, &c00, &c01, &c11, &sumsq);
	if (n > 2) {
		f->u_slope = sqrt(c11);
		f->u_offset = sqrt(c00);
		f->s_resid = sqrt(sumsq / (double)(n - 2));
	} else {
		f->u_slope = f->u_offset = f->s_resid = 0.0;	/* two points: no scatter to judge */
	}
	for (size_t i = 0; i < n; i++)
		f->resid[i] = y[i] - (f->offset + f->slope * x[i]);
	return 0;
}

/* "0:0.0012, 1:0.2134" */
static int parse_points_list(const char *s, struct cal_point *p, size_t *n, struct ad_error *err)
{
	char *copy = ad_strdup(s), *save = NULL, *tok;
	int rc = 0;

	if (!copy)
		return ad_error_set(err, AD_ERR_NOMEM, "out of memory");
	*n = 0;
	for (tok = strtok_r(copy, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
		char *colon = strchr(tok, ':');
		double m, v;
		if (*n == CAL_MAX_POINTS) {
			rc = ad_error_set(err, AD_ERR_ARG, "--points: more than %d points", CAL_MAX_POINTS);
			break;
		}
		if (!colon) {
			rc = ad_error_set(err, AD_ERR_ARG,
					  "--points: expected MASS_KG:VOLTS, got '%s'", ad_strtrim(tok));
			break;
		}
		*colon = 0;
		if (ad_parse_double(tok, &m) || ad_parse_double(colon + 1, &v)) {
			*colon = ':';
			rc = ad_error_set(err, AD_ERR_ARG,
					  "--points: expected MASS_KG:VOLTS with two numbers, got '%s'",
					  ad_strtrim(tok));
			break;
		}
		if (m < 0) {
			rc = ad_error_set(err, AD_ERR_RANGE, "--points: mass %g kg is negative", m);
			break;
		}
		p[*n].mass_kg = m;
		p[*n].volts = v;
		p[*n].sd_v = NAN;
		(*n)++;
	}
	free(copy);
	return rc;
}

/* One "kg V" (or "kg:V", "kg,V") per line; '#' starts a comment. */
static int parse_points_file(const char *path, struct cal_point *p, size_t *n,
			     struct ad_error *err)
{
	struct ad_infile in;
	char *line;
	int lineno = 0, rc;

	/* bounded, text only: /dev/zero or an endless FIFO ends with an error (common/infile.h) */
	if ((rc = ad_infile_read(&in, path, CAL_POINTS_FILE_MAX, AD_INFILE_TEXT, err)))
		return rc;
	*n = 0;
	for (char *next = in.data; (line = next) && *line && !rc;) {
		char *hash, a[128], b[128], extra[8];
		double m, v;
		if ((next = strchr(line, '\n')))
			*next++ = '\0';
		lineno++;
		if ((hash = strchr(line, '#')))
			*hash = 0;
		for (char *c = line; *c; c++)
			if (*c == ':' || *c == ',' || *c == '\t')
				*c = ' ';
		if (!*ad_strtrim(line))
			continue;
		if (sscanf(line, "%127s %127s %7s", a, b, extra) != 2 || ad_parse_double(a, &m) ||
		    ad_parse_double(b, &v) || m < 0) {
			rc = ad_error_set(err, AD_ERR_FORMAT,
					  "%s:%d: expected 'MASS_KG VOLTS' (mass >= 0), got '%.60s'",
					  path, lineno, ad_strtrim(line));
			break;
		}
		if (*n == CAL_MAX_POINTS) {
			rc = ad_error_set(err, AD_ERR_FORMAT, "%s:%d: more than %d points", path,
					  lineno, CAL_MAX_POINTS);
			break;
		}
		p[*n].mass_kg = m;
		p[*n].volts = v;
		p[*n].sd_v = NAN;
		(*n)++;
	}
	ad_infile_free(&in);
	return rc;
}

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

int cmd_calibrate(int argc, char **argv)
{
	static const struct option longopts[] = {
		{ "rig", required_argument, NULL, 'r' },
		{ "channel", required_argument, NULL, 'c' },
		{ "points", required_argument, NULL, 'p' },
		{ "points-file", required_argument, NULL, 'P' },
		{ "window", required_argument, NULL, 'w' },
		{ "settle", required_argument, NULL, 's' },
		{ "device", required_argument, NULL, 'd' },
		{ "date", required_argument, NULL, 'D' },
		{ "dry-run", no_argument, NULL, 'n' },
		{ "json", no_argument, NULL, 'j' },
		{ NULL, 0, NULL, 0 },
	};
	const char *rig_path = NULL, *chan_name = NULL, *points = NULL, *points_file = NULL;
	const char *device = NULL, *date = NULL;
	double window_s = 1.0, settle_s = 1.0, unit_n;
	int dry = 0, json = 0, c, rc, idx;
	struct ad_error err = CLI_ERROR;
	struct rig *rig;
	struct cal_point pts[CAL_MAX_POINTS];
	size_t n = 0;
	struct cal_fit fit;
	char date_buf[32];

	while ((c = getopt_long(argc, argv, "r:c:p:P:w:s:d:nj", longopts, NULL)) != -1) {
		switch (c) {
		case 'r': rig_path = optarg; break;
		case 'c': chan_name = optarg; break;
		case 'p': points = optarg; break;
		case 'P': points_file = optarg; break;
		case 'w': window_s = cli_double("--window", optarg, 1e-3, 3600); break;
		case 's': settle_s = cli_double("--settle", optarg, 0, 3600); break;
		case 'd': device = optarg; break;
		case 'D': date = optarg; break;
		case 'n': dry = 1; break;
		case 'j': json = 1; break;
		default: cli_usage_error("unknown option");
		}
	}
	if (optind < argc)
		cli_usage_error("unexpected argument '%s'", argv[optind]);
	if (!rig_path)
		cli_usage_error("--rig RIG is required");
	if (!chan_name)
		cli_usage_error("--channel NAME is required");
	if (points && points_file)
		cli_usage_error("--points and --points-file exclude each other");
	if (date) {
		int y, mo, d;
		char extra;
		if (sscanf(date, "%4d-%2d-%2d%c", &y, &mo, &d, &extra) != 3 || mo < 1 || mo > 12 ||
		    d < 1 || d > 31 || strlen(date) != 10)
			cli_usage_error("--date: expected YYYY-MM-DD, got '%s'", date);
	} else {
		today_utc(date_buf, sizeof(date_buf));
		date = date_buf;
	}
	cli_install_log(0);

	rig = calloc(1, sizeof(*rig));
	if (!rig)
		cli_die(1, "out of memory");
	if ((rc = rig_load(rig_path, rig, &err)))
		cli_die_err(&err);
	idx = rig_find_channel(rig, chan_name);
	if (idx < 0) {
		char list[512] = "";
		for (size_t i = 0; i < rig->n_channels; i++) {
			size_t l = strlen(list);
			snprintf(list + l, sizeof(list) - l, "%s%s", i ? ", " : "", rig->channels[i].name);
		}
		cli_die(2, "%s: --channel %s: no [channel %s] section (channels: %s)", rig_path,
			chan_name, chan_name, list);
	}
	struct rig_channel *ch = &rig->channels[idx];
	if (ad_force_unit_factor(ch->unit, &unit_n) != 0)
		cli_die(2, "%s:%d: [channel %s] unit = %s: calibrate fits force from known masses, so the unit must be N, kN, lbf, kgf or gf",
			rig_path, ch->line, ch->name, ch->unit);

	if (points) {
		if ((rc = parse_points_list(points, pts, &n, &err)))
			cli_die_err(&err);
	} else if (points_file) {
		if ((rc = parse_points_file(points_file, pts, &n, &err)))
			cli_die_err(&err);
	} else {
		struct meter m = { 0 };
		const char *uri = device ? device : rig->device;
		int live = isatty(STDIN_FILENO) && isatty(STDERR_FILENO);
		int is_sim;
		char line[256];

		if ((rc = daq_open(uri, &m.dev, &err))) {
			ad_error_prefix(&err, "%s: %s = %s", rig_path, device ? "--device" : "[rig] device", uri);
			cli_die(2, "%s", err.msg);
		}
		is_sim = strcmp(daq_backend(m.dev), "sim") == 0;
		m.req = daq_req_of_channel(ch);
		m.rate = rig->rate_hz;
		m.buf_scans = 65536;
		m.buf = malloc(m.buf_scans * sizeof(uint32_t));
		if (!m.buf)
			cli_die(1, "out of memory");
		if ((rc = meter_configure(&m, &err))) {
			ad_error_prefix(&err, "%s", rig_path);
			cli_die(2, "%s", err.msg);
		}
		fprintf(stderr,
			"Calibrating [channel %s] of %s on %s.\n"
			"Place each known mass on the cell, then type its mass in kg; start with 0\n"
			"(nothing on the cell); type 'done' when finished.%s\n",
			ch->name, rig_path, uri,
			is_sim ? " (simulated stand: the typed mass is placed on the cell)" : "");
		for (;;) {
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
				if (!live && !isatty(STDIN_FILENO)) {
					daq_close(m.dev);
					cli_die(2, "stdin: expected a mass in kg or 'done', got '%s'", line);
				}
				continue;
			}
			if (n == CAL_MAX_POINTS)
				cli_die(2, "more than %d points", CAL_MAX_POINTS);
			if (is_sim && (rc = daq_sim_set_load_kg(m.dev, mass, &err)))
				cli_die_err(&err);
			if ((rc = meter_measure(&m, settle_s, window_s, &mean, &sd, &err))) {
				daq_close(m.dev);
				ad_error_prefix(&err, "%s: [channel %s]", rig_path, ch->name);
				cli_die(ad_exit_status(rc), "%s", err.msg);
			}
			pts[n].mass_kg = mass;
			pts[n].volts = mean;
			pts[n].sd_v = sd;
			n++;
			fprintf(stderr, "  %.6g kg: %+.7f V (sd %.2g V over %.3g s)\n", mass, mean, sd, window_s);
		}
		daq_close(m.dev);
		free(m.buf);
	}

	if ((rc = cal_fit_points(pts, n, unit_n, &fit, &err))) {
		free(rig);
		cli_die_err(&err);
	}

	struct rig_channel cal = *ch;
	cal.cal_order = 1;
	memset(cal.cal_poly, 0, sizeof(cal.cal_poly));
	cal.cal_poly[0] = fit.offset;
	cal.cal_poly[1] = fit.slope;
	cal.cal_uncertainty = fit.u_slope;
	ad_strlcpy(cal.cal_date, date, sizeof(cal.cal_date));
	if (!dry && (rc = rig_update_calibration(rig_path, ch->name, &cal, &err))) {
		free(rig);
		cli_die_err(&err);
	}

	if (json) {
		cJSON *o = cJSON_CreateObject(), *arr = cJSON_CreateArray();
		cJSON_AddStringToObject(o, "rig", rig_path);
		cJSON_AddStringToObject(o, "channel", ch->name);
		cJSON_AddStringToObject(o, "unit", ch->unit);
		cJSON_AddNumberToObject(o, "g0_mps2", AD_G0);
		cJSON_AddNumberToObject(o, "slope", fit.slope);
		cJSON_AddNumberToObject(o, "offset", fit.offset);
		cJSON_AddNumberToObject(o, "slope_uncertainty", fit.u_slope);
		cJSON_AddNumberToObject(o, "offset_uncertainty", fit.u_offset);
		cJSON_AddNumberToObject(o, "residual_sd", fit.s_resid);
		for (size_t i = 0; i < n; i++) {
			cJSON *p = cJSON_CreateObject();
			cJSON_AddNumberToObject(p, "mass_kg", pts[i].mass_kg);
			cJSON_AddNumberToObject(p, "reading_v", pts[i].volts);
			cJSON_AddNumberToObject(p, "force", pts[i].mass_kg * AD_G0 / unit_n);
			cJSON_AddNumberToObject(p, "residual", fit.resid[i]);
			cJSON_AddItemToArray(arr, p);
		}
		cJSON_AddItemToObject(o, "points", arr);
		cJSON_AddStringToObject(o, "cal_date", date);
		cJSON_AddBoolToObject(o, "written", !dry);
		char *s = cJSON_PrintUnformatted(o);
		if (s)
			printf("%s\n", s);
		free(s);
		cJSON_Delete(o);
	} else {
		printf("calibration of [channel %s] in %s: %zu points, force = mass * %.5f m/s^2\n",
		       ch->name, rig_path, n, AD_G0);
		printf("  %10s  %14s  %14s  %14s\n", "mass_kg", "reading_V", "force_" , "residual_");
		for (size_t i = 0; i < n; i++)
			printf("  %10.6g  %14.8f  %14.6f  %14.6f\n", pts[i].mass_kg, pts[i].volts,
			       pts[i].mass_kg * AD_G0 / unit_n, fit.resid[i]);
		printf("  (force and residual in %s)\n", ch->unit);
		printf("slope: %.9g %s/V\n", fit.slope, ch->unit);
		printf("offset: %.6g %s\n", fit.offset, ch->unit);
		if (n > 2)
			printf("slope standard uncertainty: %.3g %s/V (%.3g %%)\n", fit.u_slope, ch->unit,
			       100.0 * fit.u_slope / fabs(fit.slope));
		else
			printf("slope standard uncertainty: unknown with 2 points (written as 0)\n");
		printf("residual standard deviation: %.3g %s\n", fit.s_resid, ch->unit);
		if (dry)
			printf("dry run: %s not changed\n", rig_path);
		else
			printf("written: %s [channel %s] cal_slope, cal_offset, cal_date = %s, cal_uncertainty\n",
			       rig_path, ch->name, date);
	}
	free(rig);
	return 0;
}

AD_COMMAND(calibrate, "fit a load-cell calibration from known masses into the rig file");
