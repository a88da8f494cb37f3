/*
 * cmd_thrust.c - `aerodaq thrust RUN`: the static-test reduction of a run
 * file, a foreign CSV/TSV or a motor file, with the summary, --json, the
 * .eng/.rse exports and the plot. Thin by design (STYLE.md §8): options
 * from one table, analysis in analysis/thrust.c, files in analysis/motor.c
 * and analysis/plot.c.
 *
 * To add an option: a value in enum opt_id, a row in thrust_options_table
 * (name, argument, help), a case in parse_args(); the struct thrust_cli
 * carries everything parsed.
 */
#include <cjson/cJSON.h>
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "analysis/curve.h"
#include "common/format/motor.h"
#include "analysis/plot.h"
#include "analysis/db/store.h"
#include "analysis/thrust.h"
#include "analysis/cmd/cli.h"
#include "common/err.h"
#include "common/log.h"
#include "common/util.h"
#include "common/format/series.h"

/* Export defaults (reference/static-test.md: historic RASP limit 32
 * points; the reduced impulse within 0.5 % of the measured one). */
#define EXPORT_POINTS_DEFAULT 32
#define EXPORT_REL_TOL 0.005
/* A plot of more samples than this is drawn from min/max pairs per bucket. */
#define PLOT_MAX_POINTS 20000

enum opt_id {
	OPT_JSON = 1000, OPT_ENG, OPT_RSE, OPT_POINTS, OPT_NAME, OPT_DIAMETER,
	OPT_LENGTH, OPT_DELAYS, OPT_PROP_MASS, OPT_TOTAL_MASS, OPT_MFR, OPT_TYPE,
	OPT_DELAY, OPT_PLUGGED, OPT_TARE_WINDOW, OPT_DRIFT, OPT_POST_WINDOW,
	OPT_MASS_LOSS, OPT_CAL_UNC, OPT_FILTER, OPT_PLOT, OPT_TIME_COL, OPT_FORCE_COL,
	OPT_TIME_UNIT, OPT_FORCE_UNIT, OPT_VERBOSE, OPT_STORE, OPT_MOTOR, OPT_DB,
};

static const struct {
	struct option opt;
	const char *arg, *help;
} thrust_options_table[] = {
	{ { "json", no_argument, NULL, OPT_JSON }, NULL, "print one JSON object and nothing else" },
	{ { "delay", required_argument, NULL, OPT_DELAY }, "S", "ejection delay for the designation (s)" },
	{ { "plugged", no_argument, NULL, OPT_PLUGGED }, NULL, "plugged motor: designation ends in -P" },
	{ { "prop-mass", required_argument, NULL, OPT_PROP_MASS }, "KG", "propellant mass: Isp, mass loss, export header" },
	{ { "cal-uncertainty", required_argument, NULL, OPT_CAL_UNC }, "REL", "relative standard uncertainty of the calibration slope (0.005 or 0.5%)" },
	{ { "tare-window", required_argument, NULL, OPT_TARE_WINDOW }, "S", "length of the pre-ignition tare window (default: all of it)" },
	{ { "drift", no_argument, NULL, OPT_DRIFT }, NULL, "linear zero-drift correction through pre and post windows" },
	{ { "post-window", required_argument, NULL, OPT_POST_WINDOW }, "S", "post-burn window length for --drift (default: last half after burnout)" },
	{ { "mass-loss", no_argument, NULL, OPT_MASS_LOSS }, NULL, "vertical stand: restore the burnt propellant's weight (needs --prop-mass)" },
	{ { "filter", required_argument, NULL, OPT_FILTER }, "SPEC", "zero-phase filter: lowpass:HZ or notch:HZ[:WIDTH]" },
	{ { "eng", required_argument, NULL, OPT_ENG }, "OUT.eng", "write a RASP .eng file" },
	{ { "rse", required_argument, NULL, OPT_RSE }, "OUT.rse", "write a RockSim .rse file" },
	{ { "points", required_argument, NULL, OPT_POINTS }, "N", "at most N points in the export (default 32)" },
	{ { "name", required_argument, NULL, OPT_NAME }, "NAME", "export header: motor name (e.g. I65W)" },
	{ { "diameter-mm", required_argument, NULL, OPT_DIAMETER }, "MM", "export header: diameter" },
	{ { "length-mm", required_argument, NULL, OPT_LENGTH }, "MM", "export header: length" },
	{ { "delays", required_argument, NULL, OPT_DELAYS }, "LIST", "export header: delays, e.g. 5-10-15, 0 or P" },
	{ { "total-mass", required_argument, NULL, OPT_TOTAL_MASS }, "KG", "export header: loaded motor mass" },
	{ { "mfr", required_argument, NULL, OPT_MFR }, "ABBR", "export header: manufacturer" },
	{ { "type", required_argument, NULL, OPT_TYPE }, "T", ".rse Type: single-use, reload or hybrid (optional)" },
	{ { "plot", required_argument, NULL, OPT_PLOT }, "OUT", "plot to OUT.png|.svg|.pdf|.txt (script and data beside it)" },
	{ { "time-col", required_argument, NULL, OPT_TIME_COL }, "COL", "foreign file: time column (name or 1-based index)" },
	{ { "force-col", required_argument, NULL, OPT_FORCE_COL }, "COL", "foreign file: force column (name or 1-based index)" },
	{ { "time-unit", required_argument, NULL, OPT_TIME_UNIT }, "U", "time unit: s, ms, us" },
	{ { "force-unit", required_argument, NULL, OPT_FORCE_UNIT }, "U", "force unit: N, kN, lbf, kgf, gf" },
	{ { "verbose", no_argument, NULL, OPT_VERBOSE }, NULL, "also print informational messages" },
	{ { "store", no_argument, NULL, OPT_STORE }, NULL, "store the test in the database (needs --motor)" },
	{ { "motor", required_argument, NULL, OPT_MOTOR }, "NAME", "--store: the motor it is a test of (new name: a measured motor)" },
	{ { "db", required_argument, NULL, OPT_DB }, "PATH", "--store: database (default $AERODAQ_DB, ~/.local/share/aerodaq/aerodaq.db)" },
};

struct thrust_cli {
	const char *input;
	int json, verbose;
	struct thrust_options an;
	int cal_given;
	char filter_text[64];
	const char *eng_out, *rse_out, *plot_out;
	long points;
	struct motor_curve hdr;	/* export header values (no points) */
	struct series_opts sopts;
	int store;
	const char *motor, *db;
};

void help_thrust(FILE *out);

void help_thrust(FILE *out)
{
	fprintf(out,
		"Usage: aerodaq thrust [OPTIONS] RUN\n\n"
		"Reduces a static-test record to the certification numbers: tare,\n"
		"optional drift and mass-loss corrections, stand ringing frequency,\n"
		"5 %%-of-peak burn window, total and window impulse, average and peak\n"
		"thrust, class, designation, Isp and the impulse uncertainty.\n"
		"RUN is an aerodaq run file, a foreign CSV/TSV/whitespace table\n"
		"(a 'time_s,thrust_n' header needs no options) or a .eng/.rse motor file.\n\n"
		"Options:\n");
	for (size_t i = 0; i < AD_ARRAY_SIZE(thrust_options_table); i++) {
		char left[64];
		snprintf(left, sizeof(left), "%s--%s%s%s",
			 thrust_options_table[i].opt.val == OPT_VERBOSE ? "-v, " : "",
			 thrust_options_table[i].opt.name,
			 thrust_options_table[i].arg ? " " : "",
			 thrust_options_table[i].arg ? thrust_options_table[i].arg : "");
		fprintf(out, "  %-24s %s\n", left, thrust_options_table[i].help);
	}
	fprintf(out, "\nAverage thrust is the window impulse divided by the burn time; percent\n"
		     "of class is (I - lower) / (upper - lower). See docs/analysis.md and\n"
		     "the aerodaq-thrust(1) manual page.\n");
}

/* "lowpass:30", "notch:50", "notch:50:4" */
static void parse_filter(const char *spec, struct thrust_options *o)
{
	char buf[64], *a, *b;

	if (ad_strlcpy(buf, spec, sizeof(buf)) >= sizeof(buf))
		cli_usage_error("--filter: expected lowpass:HZ or notch:HZ[:WIDTH], got '%s'", spec);
	a = strchr(buf, ':');
	if (!a)
		cli_usage_error("--filter: expected lowpass:HZ or notch:HZ[:WIDTH], got '%s'", spec);
	*a++ = '\0';
	b = strchr(a, ':');
	if (b)
		*b++ = '\0';
	if (strcasecmp(buf, "lowpass") == 0 && !b) {
		o->filter_kind = THRUST_FILTER_LOWPASS;
		o->filter_hz = cli_double("--filter lowpass", a, 1e-6, 1e9);
	} else if (strcasecmp(buf, "notch") == 0) {
		o->filter_kind = THRUST_FILTER_NOTCH;
		o->filter_hz = cli_double("--filter notch", a, 1e-6, 1e9);
		o->notch_width_hz = b ? cli_double("--filter notch width", b, 1e-6, 1e9)
				      : THRUST_NOTCH_WIDTH_HZ;
	} else {
		cli_usage_error("--filter: expected lowpass:HZ or notch:HZ[:WIDTH], got '%s'", spec);
	}
}

/* "0.005" or "0.5%" */
static double parse_relative(const char *opt, const char *v)
{
	char buf[64];
	size_t n = ad_strlcpy(buf, v, sizeof(buf));

	if (n > 0 && n < sizeof(buf) && buf[n - 1] == '%') {
		buf[n - 1] = '\0';
		return cli_double(opt, buf, 0, 100) / 100.0;
	}
	return cli_double(opt, v, 0, 1);
}

static void parse_args(int argc, char **argv, struct thrust_cli *c)
{
	struct option longopts[AD_ARRAY_SIZE(thrust_options_table) + 1];
	int ch;

	memset(c, 0, sizeof(*c));
	thrust_options_default(&c->an);
	motor_curve_init(&c->hdr);
	c->points = EXPORT_POINTS_DEFAULT;
	c->sopts.quantity = "force";
	for (size_t i = 0; i < AD_ARRAY_SIZE(thrust_options_table); i++)
		longopts[i] = thrust_options_table[i].opt;
	memset(&longopts[AD_ARRAY_SIZE(thrust_options_table)], 0, sizeof(struct option));
	optind = 1;
	while ((ch = getopt_long(argc, argv, "v", longopts, NULL)) != -1) {
		switch (ch) {
		case OPT_JSON: c->json = 1; break;
		case OPT_DELAY:
			if (c->an.delay_s == THRUST_DELAY_PLUGGED)
				cli_usage_error("--delay and --plugged exclude each other");
			c->an.delay_s = cli_double("--delay", optarg, 0, 1000);
			break;
		case OPT_PLUGGED:
			if (c->an.delay_s >= 0)
				cli_usage_error("--delay and --plugged exclude each other");
			c->an.delay_s = THRUST_DELAY_PLUGGED;
			break;
		case OPT_PROP_MASS:
			c->an.prop_mass_kg = cli_double("--prop-mass", optarg, 1e-9, 1e6);
			c->hdr.prop_mass_kg = c->an.prop_mass_kg;
			break;
		case OPT_CAL_UNC:
			c->an.cal_rel_uncertainty = parse_relative("--cal-uncertainty", optarg);
			c->cal_given = 1;
			break;
		case OPT_TARE_WINDOW:
			c->an.tare_window_s = cli_double("--tare-window", optarg, 1e-9, 1e9);
			break;
		case OPT_DRIFT: c->an.drift_correction = 1; break;
		case OPT_POST_WINDOW:
			c->an.post_window_s = cli_double("--post-window", optarg, 1e-9, 1e9);
			break;
		case OPT_MASS_LOSS: c->an.mass_loss = 1; break;
		case OPT_FILTER:
			parse_filter(optarg, &c->an);
			ad_strlcpy(c->filter_text, optarg, sizeof(c->filter_text));
			break;
		case OPT_ENG: c->eng_out = optarg; break;
		case OPT_RSE: c->rse_out = optarg; break;
		case OPT_POINTS: c->points = cli_long("--points", optarg, 3, 100000); break;
		case OPT_NAME: ad_strlcpy(c->hdr.name, optarg, sizeof(c->hdr.name)); break;
		case OPT_DIAMETER:
			c->hdr.diameter_mm = cli_double("--diameter-mm", optarg, 1e-3, 1e5);
			break;
		case OPT_LENGTH:
			c->hdr.length_mm = cli_double("--length-mm", optarg, 1e-3, 1e6);
			break;
		case OPT_DELAYS: ad_strlcpy(c->hdr.delays, optarg, sizeof(c->hdr.delays)); break;
		case OPT_TOTAL_MASS:
			c->hdr.total_mass_kg = cli_double("--total-mass", optarg, 1e-9, 1e6);
			break;
		case OPT_MFR: ad_strlcpy(c->hdr.manufacturer, optarg, sizeof(c->hdr.manufacturer)); break;
		case OPT_TYPE:
			if (strcmp(optarg, "single-use") && strcmp(optarg, "reload") &&
			    strcmp(optarg, "hybrid"))
				cli_usage_error("--type: expected single-use, reload or hybrid, got '%s'",
						optarg);
			ad_strlcpy(c->hdr.type, optarg, sizeof(c->hdr.type));
			break;
		case OPT_PLOT: c->plot_out = optarg; break;
		case OPT_TIME_COL: c->sopts.time_col = optarg; break;
		case OPT_FORCE_COL: c->sopts.value_col = optarg; break;
		case OPT_TIME_UNIT: {
			double f;
			if (ad_time_unit_factor(optarg, &f) != 0)
				cli_usage_error("--time-unit: expected s, ms or us, got '%s'", optarg);
			c->sopts.time_unit = optarg;
			break;
		}
		case OPT_FORCE_UNIT: {
			double f;
			if (ad_force_unit_factor(optarg, &f) != 0)
				cli_usage_error("--force-unit: expected N, kN, lbf, kgf or gf, got '%s'",
						optarg);
			c->sopts.value_unit = optarg;
			break;
		}
		case 'v':
		case OPT_VERBOSE: c->verbose = 1; break;
		case OPT_STORE: c->store = 1; break;
		case OPT_MOTOR: c->motor = optarg; break;
		case OPT_DB: c->db = optarg; break;
		default: cli_usage_error("unknown option");
		}
	}
	if (optind >= argc)
		cli_usage_error("expected a run file (RUN)");
	c->input = argv[optind++];
	if (optind < argc)
		cli_usage_error("unexpected argument '%s'", argv[optind]);
	if (c->store != (c->motor != NULL))
		cli_usage_error("--store and --motor NAME go together");
	if (c->db && !c->store)
		cli_usage_error("--db is the database of --store; give --store --motor NAME too");
	if (c->an.mass_loss && !(c->an.prop_mass_kg > 0))
		cli_usage_error("--mass-loss needs --prop-mass KG (the propellant mass)");
	if (c->an.post_window_s > 0 && !c->an.drift_correction)
		cli_usage_error("--post-window is the window of --drift; give --drift too");
	if (c->eng_out || c->rse_out) {
		/* every header value, before any work: never a placeholder */
		char missing[256] = "";
		const struct { int miss; const char *opt; } req[] = {
			{ !c->hdr.name[0], "--name" }, { !(c->hdr.diameter_mm > 0), "--diameter-mm" },
			{ !(c->hdr.length_mm > 0), "--length-mm" }, { !c->hdr.delays[0], "--delays" },
			{ !(c->hdr.prop_mass_kg > 0), "--prop-mass" },
			{ !(c->hdr.total_mass_kg > 0), "--total-mass" },
			{ !c->hdr.manufacturer[0], "--mfr" },
		};
		for (size_t i = 0; i < AD_ARRAY_SIZE(req); i++)
			if (req[i].miss) {
				size_t l = strlen(missing);
				snprintf(missing + l, sizeof(missing) - l, "%s%s", l ? ", " : "",
					 req[i].opt);
			}
		if (missing[0])
			cli_usage_error("%s needs the motor header values: missing %s",
					c->eng_out ? "--eng" : "--rse", missing);
	}
}

/* The data to analyse: a motor file's curve (with its (0,0)) or a series. */
struct input {
	double *t, *f;
	size_t n;
	double rate_hz;		/* from the run file, or 0 */
	char column[64];
	int is_motor;
	struct series s;
};

static int load_input(struct thrust_cli *c, struct input *in, struct ad_error *err)
{
	const char *dot = strrchr(c->input, '.');
	int rc;

	memset(in, 0, sizeof(*in));
	if (dot && (strcasecmp(dot, ".eng") == 0 || strcasecmp(dot, ".rse") == 0)) {
		struct motor_curve m;
		size_t count = 0;
		rc = motor_read(c->input, 0, &m, &count, err);
		if (rc)
			return rc;
		if (count > 1)
			cli_warn("%s holds %zu motors; analysing the first, '%s'", c->input, count,
				m.name);
		in->n = m.n + 1;
		in->t = malloc(in->n * sizeof(double));
		in->f = malloc(in->n * sizeof(double));
		if (!in->t || !in->f) {
			motor_curve_free(&m);
			return ad_error_set(err, AD_ERR_NOMEM, "out of memory");
		}
		/* the implied (0,0) start; a file with its own t = 0 point keeps it */
		if (m.t_s[0] == 0) {
			in->n = m.n;
			memcpy(in->t, m.t_s, m.n * sizeof(double));
			memcpy(in->f, m.f_n, m.n * sizeof(double));
		} else {
			in->t[0] = in->f[0] = 0;
			memcpy(in->t + 1, m.t_s, m.n * sizeof(double));
			memcpy(in->f + 1, m.f_n, m.n * sizeof(double));
		}
		snprintf(in->column, sizeof(in->column), "%s", m.name);
		/* the header's propellant mass gives Isp unless --prop-mass says otherwise */
		if (!(c->an.prop_mass_kg > 0) && m.prop_mass_kg > 0)
			c->an.prop_mass_kg = m.prop_mass_kg;
		in->is_motor = 1;
		motor_curve_free(&m);
		return 0;
	}
	rc = series_load(c->input, &c->sopts, &in->s, err);
	if (rc)
		return rc;
	in->t = in->s.t_s;
	in->f = in->s.v;
	in->n = in->s.n;
	in->rate_hz = in->s.table && in->s.table->is_runfile ? in->s.rate_hz : 0;
	ad_strlcpy(in->column, in->s.value_column, sizeof(in->column));
	return 0;
}

static void free_input(struct input *in)
{
	if (in->is_motor) {
		free(in->t);
		free(in->f);
	} else {
		series_free(&in->s);
	}
}

/*
 * Relative calibration uncertainty from the run file: the channel whose
 * column is the analysed one has "channel.NAME.cal_uncertainty" (standard
 * uncertainty of the slope, unit per V) and "channel.NAME.calibration"
 * (polynomial c0 c1 ...; the slope is c1). Returns -1 when not found.
 */
static double runfile_cal_rel(const struct input *in)
{
	const struct ad_table *t = in->s.table;
	const struct runfile_channel *ch;

	if (in->is_motor || !t || !t->is_runfile ||
	    !(ch = runfile_channel_of_column(t, in->column)))
		return -1;
	if (!(ch->have & RUNFILE_HAVE_CAL_UNCERTAINTY) || !(ch->have & RUNFILE_HAVE_CALIBRATION) ||
	    ch->n_calibration < 2 || ch->calibration[1] == 0)
		return -1;
	return fabs(ch->cal_uncertainty / ch->calibration[1]);
}

static const char *filter_desc(const struct thrust_cli *c, char *buf, size_t size)
{
	if (c->an.filter_kind == THRUST_FILTER_LOWPASS)
		snprintf(buf, size, "zero-phase low-pass %g Hz", c->an.filter_hz);
	else if (c->an.filter_kind == THRUST_FILTER_NOTCH)
		snprintf(buf, size, "zero-phase notch %g Hz, width %g Hz", c->an.filter_hz,
			 c->an.notch_width_hz);
	else
		snprintf(buf, size, "none");
	return buf;
}

/*
 * The exported curve: the corrected thrust between the total-impulse
 * region's zero crossings, time measured from the first crossing, with
 * exact zeros at both ends, reduced to --points points.
 */
static int export_curve(const struct thrust_cli *c, const struct input *in,
			const double *corr, const struct thrust_result *r,
			struct motor_curve *out, struct ad_error *err)
{
	size_t cap = in->n + 2, k = 0;
	double *t = malloc(cap * sizeof(double)), *f = malloc(cap * sizeof(double));
	int rc;

	if (!t || !f) {
		free(t);
		free(f);
		return ad_error_set(err, AD_ERR_NOMEM, "out of memory");
	}
	t[k] = 0;
	f[k++] = 0;
	for (size_t i = 0; i < in->n; i++)
		if (in->t[i] > r->thrust_start_s && in->t[i] < r->thrust_end_s) {
			t[k] = in->t[i] - r->thrust_start_s;
			f[k++] = corr[i] > 0 ? corr[i] : 0;
		}
	if (r->thrust_end_s - r->thrust_start_s > t[k - 1]) {
		t[k] = r->thrust_end_s - r->thrust_start_s;
		f[k++] = 0;
	}
	rc = curve_reduce(t, f, k, (size_t)c->points, EXPORT_REL_TOL, out, err);
	free(t);
	free(f);
	return rc;
}

static void provenance(const struct thrust_cli *c, const struct thrust_result *r,
		       size_t n_points, char *buf, size_t size)
{
	char when[40], fd[96];
	const char *base = strrchr(c->input, '/');

	ad_utc_iso8601(when, sizeof(when));
	snprintf(buf, size,
		 "%s: static test analysed by aerodaq %s on %s\n"
		 "total impulse %.2f N s +- %.2f (k=1), burn time %.3f s (5 %% of peak), "
		 "average %.2f N, peak %.2f N\n"
		 "%zu points reduced from %zu samples at %.6g Hz; tare %.4g N%s%s; filter %s",
		 base ? base + 1 : c->input, AD_VERSION, when, r->total_impulse_ns,
		 r->impulse_uncertainty_ns, r->burn_time_s, r->average_thrust_n, r->peak_thrust_n,
		 n_points, r->samples, r->rate_hz, r->tare_n,
		 c->an.drift_correction ? ", drift corrected" : "",
		 c->an.mass_loss ? ", mass loss corrected" : "", filter_desc(c, fd, sizeof(fd)));
}

static int write_exports(const struct thrust_cli *c, const struct input *in,
			 const double *corr, const struct thrust_result *r,
			 struct ad_error *err)
{
	struct motor_curve m;
	int rc;

	rc = export_curve(c, in, corr, r, &m, err);
	if (rc)
		return rc;
	memcpy(m.name, c->hdr.name, sizeof(m.name));
	memcpy(m.manufacturer, c->hdr.manufacturer, sizeof(m.manufacturer));
	memcpy(m.delays, c->hdr.delays, sizeof(m.delays));
	memcpy(m.type, c->hdr.type, sizeof(m.type));
	m.diameter_mm = c->hdr.diameter_mm;
	m.length_mm = c->hdr.length_mm;
	m.prop_mass_kg = c->hdr.prop_mass_kg;
	m.total_mass_kg = c->hdr.total_mass_kg;
	provenance(c, r, m.n, m.comment, sizeof(m.comment));
	if (c->eng_out && (rc = motor_write_eng(c->eng_out, &m, err)) == 0)
		cli_info("wrote %s (%zu points)", c->eng_out, m.n);
	if (!rc && c->rse_out && (rc = curve_write_rse(c->rse_out, &m, err)) == 0)
		cli_info("wrote %s (%zu points)", c->rse_out, m.n);
	motor_curve_free(&m);
	return rc;
}

/*
 * --store: the test (the exported curve, every number of r, the options,
 * the run file and the command line) into the database, one transaction
 * (analysis/store.h). *test_id receives the stored test's id.
 */
static int store_test(const struct thrust_cli *c, const struct input *in, const double *corr,
		      const struct thrust_result *r, const char *cmdline, int64_t *test_id,
		      char *db_path, size_t db_size, struct ad_error *err)
{
	struct store_provenance p = { 0 };
	struct motor_curve m;
	struct store *st;
	int rc = export_curve(c, in, corr, r, &m, err);

	if (rc)
		return rc;
	ad_strlcpy(m.name, c->hdr.name[0] ? c->hdr.name : c->motor, sizeof(m.name));
	memcpy(m.manufacturer, c->hdr.manufacturer, sizeof(m.manufacturer));
	memcpy(m.delays, c->hdr.delays, sizeof(m.delays));
	m.diameter_mm = c->hdr.diameter_mm;
	m.length_mm = c->hdr.length_mm;
	m.prop_mass_kg = c->hdr.prop_mass_kg;
	m.total_mass_kg = c->hdr.total_mass_kg;
	p.run_path = c->input;
	p.command = cmdline;
	p.rig = !in->is_motor && in->s.table ? table_meta(in->s.table, "rig_name") : NULL;
	rc = store_open(c->db, &st, err);
	if (!rc) {
		rc = store_add_static_test(st, c->motor, &m, r, &c->an, &p, test_id, err);
		ad_strlcpy(db_path, store_path(st), db_size);
		store_close(st);
	}
	motor_curve_free(&m);
	return rc;
}

/* The plot: the curve, the burn window shaded, peak and average marked. */
static int make_plot(const struct thrust_cli *c, const struct input *in, const double *corr,
		     const struct thrust_result *r, struct ad_error *err)
{
	struct plot *p;
	const char *curve, *peak, *avg;
	double *rows, pk[2] = { r->peak_time_s, r->peak_thrust_n };
	double av[4] = { r->ignition_time_s, r->average_thrust_n, r->burnout_time_s,
			 r->average_thrust_n };
	size_t nr = 0;
	int rc = plot_new(c->plot_out, &p, err);

	if (rc)
		return rc;
	rows = malloc(2 * (in->n < PLOT_MAX_POINTS ? in->n : PLOT_MAX_POINTS + 2) * sizeof(double));
	if (!rows) {
		plot_free(p);
		return ad_error_set(err, AD_ERR_NOMEM, "out of memory");
	}
	if (in->n <= PLOT_MAX_POINTS) {
		for (size_t i = 0; i < in->n; i++) {
			rows[2 * nr] = in->t[i];
			rows[2 * nr++ + 1] = corr[i];
		}
	} else {
		/* min and max of each bucket, in time order: the envelope survives */
		size_t buckets = PLOT_MAX_POINTS / 2;
		for (size_t b = 0; b < buckets; b++) {
			size_t a = b * in->n / buckets, e = (b + 1) * in->n / buckets;
			size_t imin = a, imax = a;
			for (size_t i = a; i < e; i++) {
				if (corr[i] < corr[imin])
					imin = i;
				if (corr[i] > corr[imax])
					imax = i;
			}
			size_t first = imin < imax ? imin : imax, second = imin < imax ? imax : imin;
			rows[2 * nr] = in->t[first];
			rows[2 * nr++ + 1] = corr[first];
			if (second != first) {
				rows[2 * nr] = in->t[second];
				rows[2 * nr++ + 1] = corr[second];
			}
		}
	}
	rc = plot_data(p, rows, nr, 2, &curve, err);
	free(rows);
	if (!rc)
		rc = plot_data(p, pk, 1, 2, &peak, err);
	if (!rc)
		rc = plot_data(p, av, 2, 2, &avg, err);
	if (rc) {
		plot_free(p);
		return rc;
	}
	{
		const char *base = strrchr(c->input, '/');
		char fd[96];
		plot_cmd(p, "set title \"%s: %s, %.1f N s (class %s, %.0f %%); filter: %s\" "
			    "noenhanced", base ? base + 1 : c->input, r->designation,
			 r->total_impulse_ns, r->impulse_class, r->percent_of_class,
			 filter_desc(c, fd, sizeof(fd)));
		plot_cmd(p, "set offsets 0, 0, graph 0.05, graph 0.02");
		plot_cmd(p, "set xlabel 'time (s)'");
		plot_cmd(p, "set ylabel 'thrust (N)'");
		plot_cmd(p, "set grid");
		plot_cmd(p, "set key top right");
		plot_cmd(p, "set object 1 rect from %.9g, graph 0 to %.9g, graph 1 "
			    "fillcolor rgb '#dde8ff' fillstyle solid 0.6 noborder behind",
			 r->ignition_time_s, r->burnout_time_s);
		plot_cmd(p, "set label 1 'burn window %.3f s (5 %% of peak)' at %.9g, graph 0.04 "
			    "offset 0.5,0 noenhanced", r->burn_time_s, r->ignition_time_s);
		plot_cmd(p, "plot '%s' using 1:2 with lines lw 1.2 lc rgb '#1f4e9c' title 'thrust', \\\n"
			    "  '%s' using 1:2 with lines dt 2 lw 1.5 lc rgb '#2a8a2a' title 'average %.2f N', \\\n"
			    "  '%s' using 1:2 with points pt 7 ps 1.4 lc rgb '#c0392b' "
			    "title 'peak %.2f N at %.4f s'",
			 curve, avg, r->average_thrust_n, peak, r->peak_thrust_n,
			 r->peak_time_s);
	}
	rc = plot_render(p, err);
	plot_free(p);
	return rc;
}

static cJSON *num_or_null(double v)
{
	return isfinite(v) ? cJSON_CreateNumber(v) : cJSON_CreateNull();
}

static void print_json(const struct thrust_cli *c, const struct input *in,
		       const struct thrust_result *r)
{
	cJSON *o = cJSON_CreateObject();
	char fd[96], *s;

	cJSON_AddItemToObject(o, "total_impulse_ns", cJSON_CreateNumber(r->total_impulse_ns));
	cJSON_AddItemToObject(o, "window_impulse_ns", cJSON_CreateNumber(r->window_impulse_ns));
	cJSON_AddItemToObject(o, "burn_time_s", cJSON_CreateNumber(r->burn_time_s));
	cJSON_AddItemToObject(o, "ignition_time_s", cJSON_CreateNumber(r->ignition_time_s));
	cJSON_AddItemToObject(o, "burnout_time_s", cJSON_CreateNumber(r->burnout_time_s));
	cJSON_AddItemToObject(o, "average_thrust_n", cJSON_CreateNumber(r->average_thrust_n));
	cJSON_AddItemToObject(o, "peak_thrust_n", cJSON_CreateNumber(r->peak_thrust_n));
	cJSON_AddItemToObject(o, "peak_time_s", cJSON_CreateNumber(r->peak_time_s));
	cJSON_AddItemToObject(o, "impulse_class", cJSON_CreateString(r->impulse_class));
	cJSON_AddItemToObject(o, "percent_of_class", cJSON_CreateNumber(r->percent_of_class));
	cJSON_AddItemToObject(o, "designation", cJSON_CreateString(r->designation));
	cJSON_AddItemToObject(o, "isp_s", num_or_null(r->isp_s));
	cJSON_AddItemToObject(o, "impulse_uncertainty_ns",
			      cJSON_CreateNumber(r->impulse_uncertainty_ns));
	cJSON_AddItemToObject(o, "stand_frequency_hz", num_or_null(r->stand_frequency_hz));
	cJSON_AddItemToObject(o, "samples", cJSON_CreateNumber((double)r->samples));
	cJSON_AddItemToObject(o, "rate_hz", cJSON_CreateNumber(r->rate_hz));
	/* additions */
	cJSON_AddItemToObject(o, "file", cJSON_CreateString(c->input));
	cJSON_AddItemToObject(o, "column", cJSON_CreateString(in->column));
	cJSON_AddItemToObject(o, "percent_of_class_convention",
			      cJSON_CreateString("(I - lower) / (upper - lower)"));
	cJSON_AddItemToObject(o, "class_lower_ns", cJSON_CreateNumber(r->class_lower_ns));
	cJSON_AddItemToObject(o, "class_upper_ns", cJSON_CreateNumber(r->class_upper_ns));
	cJSON_AddItemToObject(o, "thrust_start_s", cJSON_CreateNumber(r->thrust_start_s));
	cJSON_AddItemToObject(o, "thrust_end_s", cJSON_CreateNumber(r->thrust_end_s));
	cJSON_AddItemToObject(o, "tare_n", cJSON_CreateNumber(r->tare_n));
	cJSON_AddItemToObject(o, "tare_samples", cJSON_CreateNumber((double)r->tare_samples));
	cJSON_AddItemToObject(o, "noise_rms_n", num_or_null(r->noise_rms_n));
	cJSON_AddItemToObject(o, "drift_n_per_s", c->an.drift_correction
			      ? cJSON_CreateNumber(r->drift_n_per_s) : cJSON_CreateNull());
	cJSON_AddItemToObject(o, "mass_loss_n", c->an.mass_loss
			      ? cJSON_CreateNumber(r->mass_loss_n) : cJSON_CreateNull());
	cJSON_AddItemToObject(o, "filter", c->an.filter_kind != THRUST_FILTER_NONE
			      ? cJSON_CreateString(filter_desc(c, fd, sizeof(fd)))
			      : cJSON_CreateNull());
	cJSON_AddItemToObject(o, "cal_rel_uncertainty",
			      cJSON_CreateNumber(c->an.cal_rel_uncertainty));
	cJSON_AddItemToObject(o, "uncertainty_calibration_ns", cJSON_CreateNumber(r->u_cal_ns));
	cJSON_AddItemToObject(o, "uncertainty_noise_ns", cJSON_CreateNumber(r->u_noise_ns));
	cJSON_AddItemToObject(o, "uncertainty_baseline_ns", cJSON_CreateNumber(r->u_tare_ns));
	s = cJSON_PrintUnformatted(o);
	if (s) {
		puts(s);
		free(s);
	}
	cJSON_Delete(o);
}

static void print_summary(const struct thrust_cli *c, const struct input *in,
			  const struct thrust_result *r)
{
	char fd[96];
	double span = in->t[in->n - 1] - in->t[0];

	printf("%s (%s)\n", c->input, in->column);
	printf("  samples         %zu at %.6g Hz over %.4g s%s\n", r->samples, r->rate_hz, span,
	       r->uniform ? "" : " (non-uniform steps)");
	if (r->tare_samples)
		printf("  tare            %.6g N: MAD-trimmed mean of %zu samples, %.4g to %.4g s "
		       "(%zu outlier%s rejected); noise %.4g N rms\n", r->tare_n, r->tare_samples,
		       r->tare_start_s, r->tare_end_s, r->tare_outliers,
		       r->tare_outliers == 1 ? "" : "s", r->noise_rms_n);
	else
		printf("  tare            none (the record starts at ignition)\n");
	if (c->an.drift_correction)
		printf("  drift           %+.6g N/s, line through the tare and %.4g to %.4g s\n",
		       r->drift_n_per_s, r->post_start_s, r->post_end_s);
	else
		printf("  drift           not corrected (--drift)\n");
	if (c->an.mass_loss)
		printf("  mass loss       %.6g N restored (%.6g kg x g0 in proportion to the "
		       "delivered impulse)\n", r->mass_loss_n, c->an.prop_mass_kg);
	else
		printf("  mass loss       not corrected (--mass-loss)\n");
	printf("  filter          %s\n", filter_desc(c, fd, sizeof(fd)));
	if (isfinite(r->stand_frequency_hz))
		printf("  stand ringing   %.4g Hz (%.3g N, %.0f dB over the noise)\n",
		       r->stand_frequency_hz, r->ring_amplitude_n, r->ring_snr_db);
	else
		printf("  stand ringing   none found\n");
	printf("  ignition        %.6g s\n", r->ignition_time_s);
	printf("  burnout         %.6g s\n", r->burnout_time_s);
	printf("  burn time       %.6g s (5 %% of peak thrust, first rise to last fall)\n",
	       r->burn_time_s);
	printf("  total impulse   %.6g N s +- %.3g N s (k = 1), %.6g to %.6g s\n",
	       r->total_impulse_ns, r->impulse_uncertainty_ns, r->thrust_start_s,
	       r->thrust_end_s);
	printf("                  (calibration %.3g, noise %.3g, baseline %.3g N s)%s\n",
	       r->u_cal_ns, r->u_noise_ns, r->u_tare_ns,
	       r->tare_samples ? "" : "; no noise estimate without pre-ignition samples");
	printf("  window impulse  %.6g N s (inside the burn window)\n", r->window_impulse_ns);
	printf("  average thrust  %.6g N (window impulse / burn time)\n", r->average_thrust_n);
	printf("  peak thrust     %.6g N at %.6g s\n", r->peak_thrust_n, r->peak_time_s);
	printf("  class           %s, %.1f %% of class ((I - lower) / (upper - lower), "
	       "%s is %g to %g N s)\n", r->impulse_class, r->percent_of_class,
	       r->impulse_class, r->class_lower_ns, r->class_upper_ns);
	printf("  designation     %s%s\n", r->designation,
	       c->an.delay_s == THRUST_DELAY_UNKNOWN ? " (no delay given: --delay S or --plugged)"
						      : "");
	if (isfinite(r->isp_s))
		printf("  Isp             %.5g s (total impulse / (%.6g kg x g0))\n", r->isp_s,
		       c->an.prop_mass_kg);
	else
		printf("  Isp             unknown (give --prop-mass KG)\n");
}

int cmd_thrust(int argc, char **argv);

int cmd_thrust(int argc, char **argv)
{
	struct thrust_cli c;
	struct input in;
	struct thrust_result r;
	struct ad_error err = CLI_ERROR;
	double *corr = NULL, rel;
	int rc, status = 0;
	int64_t test_id = 0;
	char db_path[4096] = "", cmdline[2048] = "aerodaq";

	/* the command line as typed (getopt permutes argv), for --store */
	for (int i = 0; i < argc; i++) {
		size_t l = strlen(cmdline);
		snprintf(cmdline + l, sizeof(cmdline) - l, strpbrk(argv[i], " \t\"$") ? " '%s'" : " %s",
			 argv[i]);
	}
	parse_args(argc, argv, &c);
	cli_install_log(c.verbose);
	rc = load_input(&c, &in, &err);
	if (rc)
		cli_die_err(&err);
	if (!c.cal_given && (rel = runfile_cal_rel(&in)) >= 0)
		c.an.cal_rel_uncertainty = rel;
	corr = malloc(in.n * sizeof(double));
	if (!corr)
		cli_die(1, "out of memory");
	rc = thrust_analyse(in.t, in.f, in.n, &c.an, &r, corr, &err);
	if (rc) {
		ad_error_prefix(&err, "%s", c.input);
		free(corr);
		free_input(&in);
		cli_die_err(&err);
	}
	if (in.rate_hz > 0)
		r.rate_hz = in.rate_hz;	/* the run file's own scan rate */
	if (c.eng_out || c.rse_out) {
		rc = write_exports(&c, &in, corr, &r, &err);
		if (rc) {
			free(corr);
			free_input(&in);
			cli_die_err(&err);
		}
	}
	if (c.plot_out) {
		rc = make_plot(&c, &in, corr, &r, &err);
		if (rc == AD_ERR_EXTERNAL) {
			/* the numbers still come out; say how to get the plot. A
			 * missing gnuplot is not a failure of the analysis; gnuplot
			 * failing on the script is (exit 1 after the numbers). */
			fprintf(stderr, "%s: %s\n", cli_command(), err.msg);
			if (plot_gnuplot_available())
				status = 1;
		} else if (rc) {
			free(corr);
			free_input(&in);
			cli_die_err(&err);
		}
	}
	if (c.store) {
		rc = store_test(&c, &in, corr, &r, cmdline, &test_id, db_path, sizeof(db_path),
				&err);
		if (rc) {
			free(corr);
			free_input(&in);
			cli_die_err(&err);
		}
	}
	if (c.json)
		print_json(&c, &in, &r);
	else
		print_summary(&c, &in, &r);
	if (c.store && !c.json)
		printf("  stored          static test #%lld of %s in %s\n", (long long)test_id,
		       c.motor, db_path);
	if (!c.json) {
		if (c.eng_out)
			printf("  wrote           %s\n", c.eng_out);
		if (c.rse_out)
			printf("  wrote           %s\n", c.rse_out);
		if (c.plot_out && rc == 0)
			printf("  plot            %s (script and data beside it)\n", c.plot_out);
	}
	free(corr);
	free_input(&in);
	return status;
}

AD_COMMAND(thrust, "static-test analysis: impulse, burn time, class, designation, exports");
