/*
 * cmd_thrust.c - `aerodaq thrust RUN`: the static-test reduction of a run
 * file, a foreign CSV/TSV or a motor file, with the summary, --json, the
 * .eng/.rse exports and the plot. Thin by design (STYLE.md §8): options
 * from one table (cli_opt.h), analysis in analysis/thrust.c, files in
 * common/format/motor.c and analysis/plot.c.
 *
 * To add an option: a field in struct thrust_cli and a row in thrust_opts.
 */
#include <cjson/cJSON.h>
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "analysis/cmd/cli.h"
#include "analysis/cmd/cmd_chamber.h"
#include "analysis/chamber.h"
#include "analysis/curve.h"
#include "analysis/db/store.h"
#include "analysis/db/store_chamber.h"
#include "analysis/plot.h"
#include "analysis/thrust.h"
#include "common/err.h"
#include "common/format/motor.h"
#include "common/format/series.h"
#include "common/log.h"
#include "common/util.h"

/* Export defaults (reference/static-test.md: historic RASP limit 32
 * points; the reduced impulse within 0.5 % of the measured one). */
#define EXPORT_REL_TOL 0.005
/* A plot of more samples than this is drawn from min/max pairs per bucket. */
#define PLOT_MAX_POINTS 20000

struct thrust_cli {
	const char *input;
	int json, verbose;
	struct thrust_options an;
	int plugged;
	char filter_text[64];
	const char *eng_out, *rse_out, *plot_out;
	long points;
	const char *name, *manufacturer, *delays, *type;	/* export header */
	struct motor_curve hdr;	/* export header values (no points) */
	struct series_opts sopts;
	int store;
	const char *motor, *db;
	struct chamber_cli ch;	/* the chamber analysis (cmd_chamber.h) */
};

/* "lowpass:30", "notch:50", "notch:50:4" (every frequency > 0) */
static int parse_filter(const char *spec, void *target, char *expected, size_t size)
{
	struct thrust_cli *c = target;
	struct thrust_options *o = &c->an;
	char buf[64], *a, *b;
	double hz, width = THRUST_NOTCH_WIDTH_HZ;

	snprintf(expected, size, "lowpass:HZ or notch:HZ[:WIDTH] (HZ, WIDTH > 0)");
	if (ad_strlcpy(buf, spec, sizeof(buf)) >= sizeof(buf) || !(a = strchr(buf, ':')))
		return -1;
	*a++ = '\0';
	b = strchr(a, ':');
	if (b)
		*b++ = '\0';
	if (ad_parse_double(a, &hz) || !(hz >= 1e-6 && hz <= 1e9) ||
	    (b && (ad_parse_double(b, &width) || !(width >= 1e-6 && width <= 1e9))))
		return -1;
	if (strcasecmp(buf, "lowpass") == 0 && !b)
		o->filter_kind = THRUST_FILTER_LOWPASS;
	else if (strcasecmp(buf, "notch") == 0)
		o->filter_kind = THRUST_FILTER_NOTCH;
	else
		return -1;
	o->filter_hz = hz;
	o->notch_width_hz = o->filter_kind == THRUST_FILTER_NOTCH ? width : o->notch_width_hz;
	ad_strlcpy(c->filter_text, spec, sizeof(c->filter_text));
	return 0;
}

/* "0.005" or "0.5%" */
static int parse_relative(const char *v, void *target, char *expected, size_t size)
{
	char buf[64];
	size_t n = ad_strlcpy(buf, v, sizeof(buf));
	int pct = n > 0 && n < sizeof(buf) && buf[n - 1] == '%';
	double x;

	snprintf(expected, size, "a relative uncertainty in [0, 1] or a percentage in [0, 100]%%");
	if (pct)
		buf[n - 1] = '\0';
	if (n >= sizeof(buf) || ad_parse_double(buf, &x) || x < 0 || x > (pct ? 100 : 1))
		return -1;
	*(double *)target = pct ? x / 100.0 : x;
	return 0;
}

#define OFF(f) offsetof(struct thrust_cli, f)

static const struct cli_opt thrust_opts[] = {
	{ .name = "json", .type = CLI_FLAG, .off = OFF(json),
	  .help = "print one JSON object and nothing else" },
	{ .name = "delay-s", .type = CLI_NUMBER, .unit = "s", .min = 0, .max = 1000,
	  .off = OFF(an.delay_s), .arg = "S", .group = 1,
	  .help = "ejection delay for the designation", .alias = { { "delay" } } },
	{ .name = "plugged", .type = CLI_FLAG, .off = OFF(plugged), .group = 1,
	  .help = "plugged motor: designation ends in -P" },
	{ .name = "prop-mass-kg", .type = CLI_NUMBER, .unit = "kg", .min = 1e-9, .max = 1e6,
	  .off = OFF(an.prop_mass_kg), .arg = "KG",
	  .help = "propellant mass: Isp, mass loss, export header", .alias = { { "prop-mass" } } },
	{ .name = "cal-uncertainty", .type = CLI_CUSTOM, .parse = parse_relative,
	  .off = OFF(an.cal_rel_uncertainty), .arg = "REL",
	  .help = "relative standard uncertainty of the calibration slope (0.005 or 0.5%; "
		  "default: the run file's)" },
	{ .name = "tare-window-s", .type = CLI_NUMBER, .unit = "s", .min = 1e-9, .max = 1e9,
	  .off = OFF(an.tare_window_s), .arg = "S",
	  .help = "length of the pre-ignition tare window (default: all of it)",
	  .alias = { { "tare-window" } } },
	{ .name = "drift", .type = CLI_FLAG, .off = OFF(an.drift_correction),
	  .help = "linear zero-drift correction through pre and post windows" },
	{ .name = "post-window-s", .type = CLI_NUMBER, .unit = "s", .min = 1e-9, .max = 1e9,
	  .off = OFF(an.post_window_s), .arg = "S",
	  .help = "post-burn window length for --drift (default: last half after burnout)",
	  .alias = { { "post-window" } } },
	{ .name = "mass-loss", .type = CLI_FLAG, .off = OFF(an.mass_loss),
	  .help = "vertical stand: restore the burnt propellant's weight (needs --prop-mass-kg)" },
	{ .name = "filter", .type = CLI_CUSTOM, .parse = parse_filter, .off = 0, .arg = "SPEC",
	  .help = "zero-phase filter: lowpass:HZ or notch:HZ[:WIDTH]" },
	{ .name = "eng", .type = CLI_STRING, .off = OFF(eng_out), .arg = "OUT.eng",
	  .help = "write a RASP .eng file" },
	{ .name = "rse", .type = CLI_STRING, .off = OFF(rse_out), .arg = "OUT.rse",
	  .help = "write a RockSim .rse file" },
	{ .name = "points", .type = CLI_INTEGER, .min = 3, .max = 100000, .def = "32",
	  .off = OFF(points), .arg = "N", .help = "at most N points in the export" },
	{ .name = "name", .type = CLI_STRING, .off = OFF(name), .arg = "NAME",
	  .help = "export header: motor name (e.g. I65W)" },
	{ .name = "diameter-mm", .type = CLI_NUMBER, .unit = "mm", .min = 1e-3, .max = 1e5,
	  .off = OFF(hdr.diameter_mm), .arg = "MM", .help = "export header: diameter" },
	{ .name = "length-mm", .type = CLI_NUMBER, .unit = "mm", .min = 1e-3, .max = 1e6,
	  .off = OFF(hdr.length_mm), .arg = "MM", .help = "export header: length" },
	{ .name = "delays", .type = CLI_STRING, .off = OFF(delays), .arg = "LIST",
	  .help = "export header: delays, e.g. 5-10-15, 0 or P" },
	{ .name = "motor-mass-kg", .type = CLI_NUMBER, .unit = "kg", .min = 1e-9, .max = 1e6,
	  .off = OFF(hdr.total_mass_kg), .arg = "KG", .help = "export header: loaded motor mass",
	  .alias = { { "total-mass" } } },
	{ .name = "manufacturer", .type = CLI_STRING, .off = OFF(manufacturer), .arg = "ABBR",
	  .help = "export header: manufacturer", .alias = { { "mfr" } } },
	{ .name = "type", .type = CLI_CHOICE, .choices = "single-use|reload|hybrid", .off = OFF(type),
	  .arg = "TYPE", .help = ".rse Type: single-use, reload or hybrid (optional)" },
	{ .name = "plot", .type = CLI_CUSTOM, .parse = cli_parse_plot, .off = OFF(plot_out),
	  .arg = "OUT", .help = "plot to OUT.png|.svg|.pdf|.txt (script and data beside it)" },
	{ .name = "time-column", .type = CLI_STRING, .off = OFF(sopts.time_col), .arg = "COL",
	  .help = "foreign file: time column (name or 1-based index)", .alias = { { "time-col" } } },
	{ .name = "force-column", .type = CLI_STRING, .off = OFF(sopts.value_col), .arg = "COL",
	  .help = "foreign file: force column (name or 1-based index)",
	  .alias = { { "force-col" } } },
	{ .name = "time-unit", .type = CLI_CUSTOM, .parse = cli_parse_time_unit,
	  .off = OFF(sopts.time_unit), .arg = "s|ms|us", .help = "time unit of a foreign file" },
	{ .name = "force-unit", .type = CLI_CUSTOM, .parse = cli_parse_force_unit,
	  .off = OFF(sopts.value_unit), .arg = "UNIT", .help = "force unit of a foreign file: N, kN, lbf, kgf, gf" },
	CHAMBER_CLI_OPTS(struct thrust_cli, ch),
	{ .name = "verbose", .short_name = 'v', .type = CLI_FLAG, .off = OFF(verbose),
	  .help = "also print informational messages" },
	{ .name = "store", .type = CLI_FLAG, .off = OFF(store),
	  .help = "store the test in the database (needs --motor)" },
	{ .name = "motor", .type = CLI_STRING, .off = OFF(motor), .arg = "NAME",
	  .help = "--store: the motor it is a test of (new name: a measured motor)" },
	{ .name = "db", .type = CLI_STRING, .off = OFF(db), .arg = "PATH",
	  .help = "--store: database (default $AERODAQ_DB, ~/.local/share/aerodaq/aerodaq.db)" },
};

static const struct cli_spec spec_thrust = {
	.name = "thrust",
	.usage = "thrust [OPTIONS] RUN",
	.about = "Reduces a static-test record to the certification numbers: tare,\n"
		 "optional drift and mass-loss corrections, stand ringing frequency,\n"
		 "5 %-of-peak burn window, total and window impulse, average and peak\n"
		 "thrust, class, designation, Isp and the impulse uncertainty.\n"
		 "RUN is an aerodaq run file, a foreign CSV/TSV/whitespace table\n"
		 "(a 'time_s,thrust_n' header needs no options) or a .eng/.rse motor file.\n",
	.epilog = "Average thrust is the window impulse divided by the burn time; percent\n"
		  "of class is (I - lower) / (upper - lower). A plot that cannot be made (no\n"
		  "gnuplot) is a warning: the numbers are printed, the script and data are\n"
		  "kept, and the exit status is 1. See docs/analysis.md and the\n"
		  "aerodaq-thrust(1) manual page.\n",
	.args = "RUN", .min_args = 1, .max_args = 1, .args_missing = "expected a run file (RUN)",
	.opts = CLI_TABLE(thrust_opts),
};

/* The combinations the table cannot say; 0 or 2. */
static int check_args(struct thrust_cli *c, const struct cli_parsed *p)
{
	if (c->store != (c->motor != NULL))
		return cli_usage("--store and --motor NAME go together");
	if (c->db && !c->store)
		return cli_usage("--db is the database of --store; give --store --motor NAME too");
	if (c->an.mass_loss && !(c->an.prop_mass_kg > 0))
		return cli_usage("--mass-loss needs --prop-mass-kg KG (the propellant mass)");
	if (c->an.post_window_s > 0 && !c->an.drift_correction)
		return cli_usage("%s is the window of --drift; give --drift too",
				 cli_typed(p, "post-window-s"));
	if (c->eng_out || c->rse_out) {
		/* every header value, before any work: never a placeholder */
		char missing[256] = "";
		const struct { int miss; const char *opt; } req[] = {
			{ !c->hdr.name[0], "--name" }, { !(c->hdr.diameter_mm > 0), "--diameter-mm" },
			{ !(c->hdr.length_mm > 0), "--length-mm" }, { !c->hdr.delays[0], "--delays" },
			{ !(c->hdr.prop_mass_kg > 0), "--prop-mass-kg" },
			{ !(c->hdr.total_mass_kg > 0), "--motor-mass-kg" },
			{ !c->hdr.manufacturer[0], "--manufacturer" },
		};
		for (size_t i = 0; i < AD_ARRAY_SIZE(req); i++)
			if (req[i].miss) {
				size_t l = strlen(missing);
				snprintf(missing + l, sizeof(missing) - l, "%s%s", l ? ", " : "",
					 req[i].opt);
			}
		if (missing[0])
			return cli_usage("%s needs the motor header values: missing %s",
					 c->eng_out ? "--eng" : "--rse", missing);
	}
	return 0;
}

/* Options into c; 0 or 2. */
static int parse_args(int argc, char **argv, struct thrust_cli *c, int *cal_given)
{
	struct cli_parsed p;
	int rc;

	memset(c, 0, sizeof(*c));
	thrust_options_default(&c->an);
	motor_curve_init(&c->hdr);
	c->sopts.quantity = "force";
	if ((rc = cli_parse(&spec_thrust, argc, argv, c, &p)))
		return rc;
	c->input = p.args[0];
	*cal_given = cli_given(&p, "cal-uncertainty");
	if (c->plugged)
		c->an.delay_s = THRUST_DELAY_PLUGGED;
	c->hdr.prop_mass_kg = c->an.prop_mass_kg;
	if (c->name)
		ad_strlcpy(c->hdr.name, c->name, sizeof(c->hdr.name));
	if (c->manufacturer)
		ad_strlcpy(c->hdr.manufacturer, c->manufacturer, sizeof(c->hdr.manufacturer));
	if (c->delays)
		ad_strlcpy(c->hdr.delays, c->delays, sizeof(c->hdr.delays));
	if (c->type)
		ad_strlcpy(c->hdr.type, c->type, sizeof(c->hdr.type));
	rc = check_args(c, &p);
	cli_parsed_free(&p);
	return rc;
}

/* The data to analyse: a motor file's curve (with its (0,0)) or a series. */
struct input {
	double *t, *f;
	size_t n;
	double rate_hz;		/* from the run file, or 0 */
	char column[64];
	int is_motor;
	struct series s;
	struct chamber_source src;	/* the chamber channel, when src.found */
	double *p_pa;			/* its pressure in Pa, as the transducer reads it */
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
	if ((rc = chamber_cli_probe(c->input, c->ch.pressure_column, &in->src, err)) < 0)
		return rc;
	if (in->src.found) {
		static const char *extra[1];
		extra[0] = in->src.column;
		c->sopts.extra_columns = extra;
		c->sopts.n_extra_columns = 1;
	} else if (c->ch.throat_mm > 0 || c->ch.has_grain || c->ch.ambient_pa > 0) {
		cli_note("%s has no chamber channel (role = chamber) and --pressure-column was not "
			 "given: no chamber analysis", c->input);
	}
	rc = series_load(c->input, &c->sopts, &in->s, err);
	if (rc == 0 && in->src.found)
		rc = chamber_cli_pressure_pa(in->s.table, &in->src, c->ch.pressure_unit, &in->p_pa, err);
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
	free(in->p_pa);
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

/* The chamber analysis of a record with a pressure channel. */
struct chamber_run {
	int have;
	struct chamber_options o;
	struct chamber_result r;
	double exit_mm;
	double *p_abs;		/* absolute pressure after the tare, for the plot */
};

static int chamber_step(const struct thrust_cli *c, const struct input *in,
			const struct thrust_result *r, struct chamber_run *cr, struct ad_error *err)
{
	struct chamber_cli opts = c->ch;

	memset(cr, 0, sizeof(*cr));
	if (!in->p_pa)
		return 0;
	opts.prop_mass_kg = c->an.prop_mass_kg;
	chamber_cli_merge(NULL, &opts, &in->src, &cr->o, &cr->exit_mm, NULL);
	if (!(cr->p_abs = malloc(in->n * sizeof(double))))
		return ad_error_set(err, AD_ERR_NOMEM, "out of memory");
	if (chamber_analyse(in->t, in->p_pa, in->n, r->total_impulse_ns, &cr->o, &cr->r, cr->p_abs,
			    err) < 0) {
		ad_error_prefix(err, "%s: pressure '%s'", c->input, in->src.column);
		free(cr->p_abs);
		cr->p_abs = NULL;
		return err->code;
	}
	cr->have = 1;
	return 0;
}

/* The exported curve (analysis/curve.h): between the zero crossings, --points points. */
static int export_curve(const struct thrust_cli *c, const struct input *in,
			const double *corr, const struct thrust_result *r,
			struct motor_curve *out, struct ad_error *err)
{
	return curve_export_reduce(in->t, corr, in->n, r->thrust_start_s, r->thrust_end_s,
			    (size_t)c->points, EXPORT_REL_TOL, out, err);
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

/* The chamber row of a stored test (store_chamber.h). */
static void chamber_row(const struct input *in, const struct chamber_run *cr,
			struct store_test_chamber *row)
{
	const struct chamber_result *r = &cr->r;

	store_test_chamber_init(row);
	ad_strlcpy(row->pressure_column, in->src.column, sizeof(row->pressure_column));
	ad_strlcpy(row->pressure_reference, chamber_reference_name(r->reference),
		   sizeof(row->pressure_reference));
	row->ambient_pa = r->ambient_pa;
	row->throat_mm = cr->o.throat_m > 0 ? cr->o.throat_m * 1000.0 : NAN;
	row->exit_mm = cr->exit_mm > 0 ? cr->exit_mm : NAN;
	if (cr->o.has_grain)
		grain_format(&cr->o.grain, row->grain, sizeof(row->grain));
	row->prop_mass_kg = cr->o.prop_mass_kg > 0 ? cr->o.prop_mass_kg : NAN;
	row->peak_pressure_pa = r->peak_pressure_pa;
	row->average_pressure_pa = r->average_pressure_pa;
	row->pressure_impulse_pa_s = r->pressure_impulse_pa_s;
	row->action_time_s = r->action_time_s;
	row->cstar_mps = r->cstar_mps;
	row->thrust_coefficient = r->thrust_coefficient;
	row->kn_initial = r->kn_initial;
	row->kn_peak = r->kn_peak;
}

/*
 * --store: the test (the exported curve, every number of r, the options,
 * the run file and the command line) into the database, one transaction
 * (analysis/db/store.h), with the chamber row when there is a pressure
 * channel. *test_id receives the stored test's id.
 */
static int store_test(const struct thrust_cli *c, const struct input *in, const double *corr,
		      const struct thrust_result *r, const struct chamber_run *cr,
		      const char *cmdline, int64_t *test_id, char *db_path, size_t db_size,
		      struct ad_error *err)
{
	struct store_provenance p = { 0 };
	struct motor_curve m;
	struct store *st;
	char options[1024];
	int rc = export_curve(c, in, corr, r, &m, err);

	if (rc)
		return rc;
	if ((rc = thrust_options_json(&c->an, options, sizeof(options), err)) < 0) {
		motor_curve_free(&m);
		return rc;
	}
	p.options = options;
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
		struct store_test_chamber row;
		if (cr->have)
			chamber_row(in, cr, &row);
		rc = store_add_chamber_test(st, c->motor, &m, r, &p, cr->have ? &row : NULL, test_id,
					    err);
		ad_strlcpy(db_path, store_path(st), db_size);
		store_close(st);
	}
	motor_curve_free(&m);
	return rc;
}

/* The plot: the curve, the burn window shaded, peak and average marked. */
static int make_plot(const struct thrust_cli *c, const struct input *in, const double *corr,
		     const struct thrust_result *r, const struct chamber_run *cr,
		     struct ad_error *err)
{
	struct plot *p;
	const char *curve, *peak, *avg, *pres = NULL;
	double *rows, pk[2] = { r->peak_time_s, r->peak_thrust_n };
	double av[4] = { r->ignition_time_s, r->average_thrust_n, r->burnout_time_s,
			 r->average_thrust_n };
	size_t nr;
	int rc = plot_new(c->plot_out, &p, err);

	if (rc)
		return rc;
	rows = malloc(2 * (PLOT_MAX_POINTS + 2) * sizeof(double));
	if (!rows) {
		plot_free(p);
		return ad_error_set(err, AD_ERR_NOMEM, "out of memory");
	}
	nr = plot_envelope(in->t, corr, in->n, PLOT_MAX_POINTS, rows);
	rc = plot_data(p, rows, nr, 2, &curve, err);
	if (!rc && cr->have) {
		/* the chamber pressure on the second axis, absolute, in MPa */
		nr = plot_envelope(in->t, cr->p_abs, in->n, PLOT_MAX_POINTS, rows);
		for (size_t i = 0; i < nr; i++)
			rows[2 * i + 1] *= 1e-6;
		rc = plot_data(p, rows, nr, 2, &pres, err);
	}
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
		char fd[96], title[512], quoted[1100];
		snprintf(title, sizeof(title), "%s: %s, %.1f N s (class %s, %.0f %%); filter: %s",
			 base ? base + 1 : c->input, r->designation, r->total_impulse_ns,
			 r->impulse_class, r->percent_of_class, filter_desc(c, fd, sizeof(fd)));
		plot_cmd(p, "set title %s noenhanced", plot_quote(quoted, sizeof(quoted), title));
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
		char qc[4200], qa[4200], qp[4200], qr[4200], extra[4400] = "";
		plot_quote(qc, sizeof(qc), curve);
		plot_quote(qa, sizeof(qa), avg);
		plot_quote(qp, sizeof(qp), peak);
		if (pres) {
			plot_cmd(p, "set y2label 'chamber pressure (MPa, absolute)'");
			plot_cmd(p, "set y2tics");
			plot_cmd(p, "set ytics nomirror");
			plot_cmd(p, "set y2range [0:*]");
			snprintf(extra, sizeof(extra), ", \\\n  %s using 1:2 axes x1y2 with lines lw 1.0 "
				 "lc rgb '#d35400' title 'chamber pressure (peak %.3f MPa)'",
				 plot_quote(qr, sizeof(qr), pres), cr->r.peak_pressure_pa * 1e-6);
		}
		plot_cmd(p, "plot %s using 1:2 with lines lw 1.2 lc rgb '#1f4e9c' title 'thrust', \\\n"
			    "  %s using 1:2 with lines dt 2 lw 1.5 lc rgb '#2a8a2a' title 'average %.2f N', \\\n"
			    "  %s using 1:2 with points pt 7 ps 1.4 lc rgb '#c0392b' "
			    "title 'peak %.2f N at %.4f s'%s",
			 qc, qa, r->average_thrust_n, qp, r->peak_thrust_n, r->peak_time_s, extra);
	}
	rc = plot_render(p, err);
	plot_free(p);
	return rc;
}

static int print_json(const struct thrust_cli *c, const struct input *in,
		       const struct thrust_result *r, const struct chamber_run *cr)
{
	cJSON *o = cJSON_CreateObject();
	char fd[96];

	cli_json_num(o, "total_impulse_ns", r->total_impulse_ns);
	cli_json_num(o, "window_impulse_ns", r->window_impulse_ns);
	cli_json_num(o, "burn_time_s", r->burn_time_s);
	cli_json_num(o, "ignition_time_s", r->ignition_time_s);
	cli_json_num(o, "burnout_time_s", r->burnout_time_s);
	cli_json_num(o, "average_thrust_n", r->average_thrust_n);
	cli_json_num(o, "peak_thrust_n", r->peak_thrust_n);
	cli_json_num(o, "peak_time_s", r->peak_time_s);
	cJSON_AddItemToObject(o, "impulse_class", cJSON_CreateString(r->impulse_class));
	cli_json_num(o, "percent_of_class", r->percent_of_class);
	cJSON_AddItemToObject(o, "designation", cJSON_CreateString(r->designation));
	cli_json_num(o, "isp_s", r->isp_s);
	cli_json_num(o, "impulse_uncertainty_ns", r->impulse_uncertainty_ns);
	cli_json_num(o, "stand_frequency_hz", r->stand_frequency_hz);
	cli_json_num(o, "samples", (double)r->samples);
	cli_json_num(o, "rate_hz", r->rate_hz);
	/* additions */
	cJSON_AddItemToObject(o, "file", cJSON_CreateString(c->input));
	cJSON_AddItemToObject(o, "column", cJSON_CreateString(in->column));
	cJSON_AddItemToObject(o, "percent_of_class_convention",
			      cJSON_CreateString("(I - lower) / (upper - lower)"));
	cli_json_num(o, "class_lower_ns", r->class_lower_ns);
	cli_json_num(o, "class_upper_ns", r->class_upper_ns);
	cli_json_num(o, "thrust_start_s", r->thrust_start_s);
	cli_json_num(o, "thrust_end_s", r->thrust_end_s);
	cli_json_num(o, "tare_n", r->tare_n);
	cli_json_num(o, "tare_samples", (double)r->tare_samples);
	cli_json_num(o, "noise_rms_n", r->noise_rms_n);
	cli_json_num(o, "drift_n_per_s", c->an.drift_correction ? r->drift_n_per_s : NAN);
	cli_json_num(o, "mass_loss_n", c->an.mass_loss ? r->mass_loss_n : NAN);
	cli_json_str(o, "filter", c->an.filter_kind != THRUST_FILTER_NONE
				  ? filter_desc(c, fd, sizeof(fd)) : NULL);
	cli_json_num(o, "cal_rel_uncertainty", c->an.cal_rel_uncertainty);
	cli_json_num(o, "uncertainty_calibration_ns", r->u_cal_ns);
	cli_json_num(o, "uncertainty_noise_ns", r->u_noise_ns);
	cli_json_num(o, "uncertainty_baseline_ns", r->u_tare_ns);
	chamber_cli_json(o, cr->have ? &cr->r : NULL);
	return cli_json_print(o, 0);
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

/* A value with its unit, or why it is unknown. */
static void chamber_line(const char *label, double v, const char *fmt, const char *unknown)
{
	printf("  %-16s", label);
	if (isfinite(v))
		printf(fmt, v);
	else
		printf("unknown (%s)", unknown);
	putchar('\n');
}

static void print_chamber(const struct input *in, const struct chamber_run *cr)
{
	const struct chamber_result *r = &cr->r;

	if (!cr->have)
		return;
	printf("  chamber         '%s', %s, ambient %.6g Pa (%s), tare %.6g Pa\n", in->src.column,
	       chamber_reference_name(r->reference), r->ambient_pa,
	       chamber_ambient_source_name(r->ambient_source), r->tare_pa);
	printf("  action time     %.6g s (10 %% of the peak rise, %.6g to %.6g s)\n", r->action_time_s,
	       r->action_start_s, r->action_end_s);
	printf("  peak pressure   %.6g MPa at %.6g s (absolute)\n", r->peak_pressure_pa * 1e-6,
	       r->peak_time_s);
	printf("  mean pressure   %.6g MPa over the action time (absolute)\n",
	       r->average_pressure_pa * 1e-6);
	printf("  pressure impulse %.6g Pa s +- %.3g (absolute, %.6g to %.6g s)\n",
	       r->pressure_impulse_pa_s, r->pressure_impulse_u_pa_s, r->region_start_s,
	       r->region_end_s);
	chamber_line("c*", r->cstar_mps, "%.5g m/s (A_t int P dt / m_p)",
		     "give --throat-mm and --prop-mass-kg");
	chamber_line("C_F", r->thrust_coefficient, "%.5g (int F dt / (A_t int P dt))",
		     "give --throat-mm");
	chamber_line("Kn", r->kn_initial, "%.5g initial", "give --grain and --throat-mm");
	if (isfinite(r->kn_peak))
		printf("                  %.5g peak\n", r->kn_peak);
}

/* The files asked for: .eng/.rse, the plot, the database; 0 or the exit status. */
static int outputs(const struct thrust_cli *c, const struct input *in, const double *corr,
		   const struct thrust_result *r, const struct chamber_run *cr, const char *cmdline,
		   int *plot_rc, struct ad_error *plot_err, int64_t *test_id, char *db_path,
		   size_t db_size)
{
	struct ad_error err = CLI_ERROR;

	if ((c->eng_out || c->rse_out) && write_exports(c, in, corr, r, &err))
		return cli_fail_err(&err);
	*plot_rc = c->plot_out ? make_plot(c, in, corr, r, cr, plot_err) : 0;
	if (c->store && store_test(c, in, corr, r, cr, cmdline, test_id, db_path, db_size, &err)) {
		/* the measurement is not lost: say how to store it once the cause is gone */
		if (ad_exit_status(err.code) == 2)
			return cli_fail(2, "%s; the test is NOT stored (the run file %s is unchanged)",
					err.msg, c->input);
		return cli_fail(1, "%s; the test is NOT stored. The run file %s is unchanged: "
				"store it later with: %s", err.msg, c->input, cmdline);
	}
	return 0;
}

/* The summary's last lines: what was stored and written. */
static void print_written(const struct thrust_cli *c, int plot_rc, int64_t test_id,
			  const char *db_path)
{
	if (c->store)
		printf("  stored          static test #%lld of %s in %s\n", (long long)test_id,
		       c->motor, db_path);
	if (c->eng_out)
		printf("  wrote           %s\n", c->eng_out);
	if (c->rse_out)
		printf("  wrote           %s\n", c->rse_out);
	if (c->plot_out && plot_rc == 0)
		printf("  plot            %s (script and data beside it)\n", c->plot_out);
}

/* The analysis of the loaded input and everything after it; 0 or the exit status. */
static int reduce(struct thrust_cli *c, struct input *in, int cal_given, const char *cmdline)
{
	struct thrust_result r;
	struct chamber_run cr;
	struct ad_error err = CLI_ERROR, plot_err = CLI_ERROR;
	double *corr, rel;
	int64_t test_id = 0;
	char db_path[4096] = "";
	int rc, plot_rc = 0;

	if (!cal_given && (rel = runfile_cal_rel(in)) >= 0)
		c->an.cal_rel_uncertainty = rel;
	if (!(c->an.prop_mass_kg > 0) && in->src.meta.prop_mass_kg > 0)
		c->an.prop_mass_kg = in->src.meta.prop_mass_kg;	/* the rig's [motor] */
	if (!(corr = malloc(in->n * sizeof(double))))
		return cli_fail(1, "out of memory");
	if (thrust_analyse(in->t, in->f, in->n, &c->an, &r, corr, &err)) {
		ad_error_prefix(&err, "%s", c->input);
		free(corr);
		return cli_fail_err(&err);
	}
	if (in->rate_hz > 0)
		r.rate_hz = in->rate_hz;	/* the run file's own scan rate */
	if (chamber_step(c, in, &r, &cr, &err)) {
		free(corr);
		return cli_fail_err(&err);
	}
	rc = outputs(c, in, corr, &r, &cr, cmdline, &plot_rc, &plot_err, &test_id, db_path,
		     sizeof(db_path));
	free(corr);
	free(cr.p_abs);
	if (rc)
		return rc;
	if (c->json) {
		rc = print_json(c, in, &r, &cr);
	} else {
		print_summary(c, in, &r);
		print_chamber(in, &cr);
		print_written(c, plot_rc, test_id, db_path);
	}
	return cli_plot_finish(plot_rc, &plot_err) ? CLI_PLOT_FAILED : rc;
}

int cmd_thrust(int argc, char **argv);

int cmd_thrust(int argc, char **argv)
{
	struct thrust_cli c;
	struct input in;
	struct ad_error err = CLI_ERROR;
	char cmdline[2048];
	int rc, cal_given;

	cli_command_line(argc, argv, cmdline, sizeof(cmdline));	/* as typed, for --store */
	if ((rc = parse_args(argc, argv, &c, &cal_given)))
		return rc;
	cli_install_log(c.verbose);
	if (load_input(&c, &in, &err))
		return cli_fail_err(&err);
	rc = reduce(&c, &in, cal_given, cmdline);
	free_input(&in);
	return rc;
}

AD_COMMAND(thrust, "static-test analysis: impulse, burn time, class, designation, exports");
