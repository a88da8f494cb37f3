/*
 * cmd_burnrate.c - `aerodaq burnrate SOURCE...`: a propellant's burn-rate
 * law r = a P^n from static firings of BATES grains through different
 * throats (analysis/burnrate.c), with Nakka's single point of each
 * firing, the plot of r against P, an openMotor motor file (--ric) and
 * the law stored in the database (--propellant). Manual:
 * docs/man/aerodaq-burnrate.1; the method: docs/custom-motors.md.
 *
 * A SOURCE is a record with a chamber channel, "RUN?throat_mm=7.9&
 * prop_mass_kg=0.31" (the query habit of the device URIs: a firing's own
 * values before the options' and the run file's), or "test:ID", a static
 * test stored with its chamber figures.
 */
#include <cjson/cJSON.h>
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>

#include "analysis/burnrate.h"
#include "analysis/chamber.h"
#include "analysis/cmd/cli.h"
#include "analysis/cmd/cmd_chamber.h"
#include "analysis/db/store.h"
#include "analysis/db/store_chamber.h"
#include "analysis/plot.h"
#include "analysis/thrust.h"
#include "common/format/ric.h"
#include "common/format/series.h"
#include "common/nozzle.h"
#include "common/outfile.h"
#include "common/units.h"
#include "common/util.h"

int cmd_burnrate(int argc, char **argv);

/* The .ric's exhaust when not given: a generic gamma and molar mass (only T/M sets c*). */
#define BURNRATE_RIC_GAMMA 1.2
#define BURNRATE_RIC_MOLAR_MASS 25.0
/* Points of a firing drawn in the plot, at most. */
#define BURNRATE_PLOT_POINTS 600
/* in/(s psi^n) of a in m/(s Pa^n): r in inches, P in psi (NIST SP 811). */
#define BURNRATE_IN_M 0.0254
#define BURNRATE_PSI_PA 6894.757293168361

struct burnrate_cli {
	int json, verbose, force;
	struct chamber_cli ch;	/* every source's defaults */
	const char *plot_out, *ric_out, *propellant, *db;
	double steady_fraction, gamma, molar_mass;
	long ric_source;
};

#define OFF(f) offsetof(struct burnrate_cli, f)

static const struct cli_opt burnrate_opts[] = {
	{ .name = "json", .type = CLI_FLAG, .off = OFF(json),
	  .help = "print one JSON object and nothing else" },
	{ .name = "prop-mass-kg", .type = CLI_NUMBER, .unit = "kg", .min = 1e-6, .max = 1e4,
	  .off = OFF(ch.prop_mass_kg), .arg = "KG",
	  .help = "propellant mass of a firing (default: its rig's [motor])",
	  .alias = { { "prop-mass", .synonym = 1 } } },
	{ .name = "density-kg-m3", .type = CLI_NUMBER, .unit = "kg/m3", .min = 100, .max = 2e4,
	  .off = OFF(ch.density_kg_m3), .arg = "RHO",
	  .help = "propellant density (default: propellant mass / grain volume)",
	  .alias = { { "density", .synonym = 1 } } },
	CHAMBER_CLI_OPTS(struct burnrate_cli, ch),
	{ .name = "steady-fraction", .type = CLI_NUMBER, .unit = "", .min = 0.05, .max = 0.99,
	  .off = OFF(steady_fraction), .arg = "F", .def = "0.5",
	  .help = "the steady part: the pressure rise above this fraction of its peak" },
	{ .name = "plot", .type = CLI_CUSTOM, .parse = cli_parse_plot, .off = OFF(plot_out),
	  .arg = "OUT", .help = "plot r against P on log axes with the fit (.png|.svg|.pdf|.txt)" },
	{ .name = "ric", .type = CLI_STRING, .off = OFF(ric_out), .arg = "FILE",
	  .help = "write an openMotor 0.5 motor file: the fitted propellant, a source's grain and nozzle" },
	{ .name = "ric-source", .type = CLI_INTEGER, .min = 1, .max = 1000, .def = "1",
	  .off = OFF(ric_source), .arg = "K", .help = "--ric: the grain and nozzle of the K-th source" },
	{ .name = "gamma", .type = CLI_NUMBER, .unit = "", .min = 1.01, .max = 2, .def = "1.2",
	  .off = OFF(gamma), .arg = "K", .help = "--ric: the exhaust's ratio of specific heats" },
	{ .name = "molar-mass-g-mol", .type = CLI_NUMBER, .unit = "g/mol", .min = 1, .max = 100,
	  .def = "25", .off = OFF(molar_mass), .arg = "M",
	  .help = "--ric: the exhaust's molar mass (with the measured c*, it sets the temperature)" },
	{ .name = "propellant", .type = CLI_STRING, .off = OFF(propellant), .arg = "NAME",
	  .help = "store the law in the database as propellant NAME" },
	{ .name = "db", .type = CLI_STRING, .off = OFF(db), .arg = "PATH",
	  .help = "the database of --propellant and test:ID (default $AERODAQ_DB)" },
	{ .name = "force", .short_name = 'f', .type = CLI_FLAG, .off = OFF(force),
	  .help = "overwrite an existing --ric, --plot or stored propellant" },
	{ .name = "verbose", .short_name = 'v', .type = CLI_FLAG, .off = OFF(verbose),
	  .help = "also print informational messages" },
};

static const struct cli_spec spec_burnrate = {
	.name = "burnrate",
	.usage = "burnrate [OPTIONS] SOURCE...",
	.about = "Fits a propellant's burn-rate law r = a P^n (r in m/s, P absolute in Pa)\n"
		 "to static firings of BATES grains, by the mass-flow method: each instant of\n"
		 "a firing's steady part gives a point (P, r) from its own c*; the law is\n"
		 "fitted in log space over every firing, with standard errors. Nakka's\n"
		 "single-point method (web over web burn time) is given for each firing.\n"
		 "SOURCE is a record with a chamber channel, RUN?throat_mm=D&prop_mass_kg=KG\n"
		 "(also grain=, exit_mm=, ambient_pa=, pressure_column=, pressure_unit=,\n"
		 "pressure_reference=, density_kg_m3=), or test:ID (a stored static test).\n",
	.epilog = "A source's query comes first, then the options, then its run file's [motor].\n"
		  "Fire the same grains through three or more throats to spread the pressure.\n"
		  "See docs/custom-motors.md and the aerodaq-burnrate(1) manual page.\n",
	.args = "SOURCE...", .min_args = 1, .max_args = -1,
	.args_missing = "expected one or more firings (SOURCE...)",
	.opts = CLI_TABLE(burnrate_opts),
};

/* One firing: its source and everything made of it. */
struct source {
	const char *text;		/* as given */
	char path[4096];
	char qbuf[1024];		/* the query's strings live here */
	struct chamber_cli q;
	int64_t test_id;
	struct chamber_source src;
	struct series s;
	int loaded;
	double *p_pa, *p_abs;
	struct thrust_result tr;
	struct chamber_options co;
	double exit_mm, density;
	struct chamber_result ch;
	struct burnrate_firing f;
};

static void source_free(struct source *s)
{
	burnrate_firing_free(&s->f);
	free(s->p_pa);
	free(s->p_abs);
	if (s->loaded)
		series_free(&s->s);
}

/* ---- a source's query ----------------------------------------------------- */

static int query_number(const struct source *s, const char *key, const char *v, double lo,
			double hi, double *out)
{
	double d;

	if (ad_parse_double(v, &d) != 0 || !(d >= lo && d <= hi))
		return cli_usage("%s: %s: expected a number in [%g, %g], got '%s'", s->text, key, lo, hi,
				 v);
	*out = d;
	return 0;
}

/* One key=value of a query into s->q; 0 or 2. */
static int query_key(struct source *s, const char *key, const char *v)
{
	struct { const char *k; double lo, hi; size_t off; } nums[] = {
		{ "throat_mm", 0.1, 500, offsetof(struct chamber_cli, throat_mm) },
		{ "exit_mm", 0.1, 2000, offsetof(struct chamber_cli, exit_mm) },
		{ "prop_mass_kg", 1e-6, 1e4, offsetof(struct chamber_cli, prop_mass_kg) },
		{ "ambient_pa", 1e3, 2e5, offsetof(struct chamber_cli, ambient_pa) },
		{ "density_kg_m3", 100, 2e4, offsetof(struct chamber_cli, density_kg_m3) },
	};
	char why[200];

	for (size_t i = 0; i < AD_ARRAY_SIZE(nums); i++)
		if (strcmp(key, nums[i].k) == 0)
			return query_number(s, key, v, nums[i].lo, nums[i].hi,
					    (double *)((char *)&s->q + nums[i].off));
	if (strcmp(key, "grain") == 0) {
		if (grain_parse(v, &s->q.grain, why, sizeof(why)) != 0)
			return cli_usage("%s: grain: %s, got '%s'", s->text, why, v);
		s->q.has_grain = 1;
	} else if (strcmp(key, "pressure_column") == 0) {
		s->q.pressure_column = v;
	} else if (strcmp(key, "pressure_unit") == 0) {
		char list[128];
		if (!ad_unit_find(v, AD_Q_PRESSURE))
			return cli_usage("%s: pressure_unit: expected %s, got '%s'", s->text,
					 ad_unit_list(AD_Q_PRESSURE, ", ", list, sizeof(list)), v);
		s->q.pressure_unit = v;
	} else if (strcmp(key, "pressure_reference") == 0) {
		if (strcmp(v, "gauge") != 0 && strcmp(v, "absolute") != 0)
			return cli_usage("%s: pressure_reference: expected gauge or absolute, got '%s'",
					 s->text, v);
		s->q.pressure_reference = v;
	} else {
		return cli_usage("%s: unknown key '%s' (known: throat_mm, exit_mm, prop_mass_kg, grain, "
				 "ambient_pa, density_kg_m3, pressure_column, pressure_unit, "
				 "pressure_reference)", s->text, key);
	}
	return 0;
}

/* "RUN", "RUN?k=v&k=v" or "test:ID" into s; 0 or 2. */
static int parse_source(const char *text, struct source *s)
{
	struct stat sb;
	const char *qm;
	char *save = NULL, *kv;
	long id;

	memset(s, 0, sizeof(*s));
	s->text = text;
	if (strncmp(text, "test:", 5) == 0) {
		if (ad_parse_long(text + 5, &id) != 0 || id < 1)
			return cli_usage("%s: expected test:ID with ID a stored test's number", text);
		s->test_id = id;
		return 0;
	}
	/* a file whose name has a '?' is that file */
	qm = stat(text, &sb) == 0 ? NULL : strchr(text, '?');
	if (snprintf(s->path, sizeof(s->path), "%.*s", qm ? (int)(qm - text) : (int)strlen(text),
		     text) >= (int)sizeof(s->path))
		return cli_usage("%s: path too long", text);
	if (!qm)
		return 0;
	if (ad_strlcpy(s->qbuf, qm + 1, sizeof(s->qbuf)) >= sizeof(s->qbuf))
		return cli_usage("%s: query too long", text);
	for (kv = strtok_r(s->qbuf, "&", &save); kv; kv = strtok_r(NULL, "&", &save)) {
		char *eq = strchr(kv, '=');
		int rc;
		if (!eq || eq == kv)
			return cli_usage("%s: '%s': expected key=value", text, kv);
		*eq = '\0';
		if ((rc = query_key(s, kv, eq + 1)))
			return rc;
	}
	return 0;
}

/* test:ID: the stored test's run file (unchanged since) and its motor as the query. */
static int resolve_test(struct source *s, struct store *st, struct ad_error *err)
{
	struct store_test_chamber c;
	char sha[65];
	int rc;
	static const char *const refs[] = { "gauge", "absolute" };

	if ((rc = store_get_test_chamber(st, s->test_id, &c, err)) < 0)
		return rc;
	if (!c.run_path[0])
		return ad_error_set(err, AD_ERR_NOTFOUND, "%s: the test was stored without its run file",
				    s->text);
	if ((rc = store_sha256_file(c.run_path, sha, err)) < 0) {
		ad_error_prefix(err, "%s: the test's run file", s->text);
		return rc;
	}
	if (c.run_sha256[0] && strcmp(sha, c.run_sha256) != 0)
		return ad_error_set(err, AD_ERR_FORMAT,
				    "%s: %s changed since the test was stored (SHA-256 %.12s..., stored %.12s...)",
				    s->text, c.run_path, sha, c.run_sha256);
	ad_strlcpy(s->path, c.run_path, sizeof(s->path));
	s->q.throat_mm = isfinite(c.throat_mm) ? c.throat_mm : 0;
	s->q.exit_mm = isfinite(c.exit_mm) ? c.exit_mm : 0;
	s->q.prop_mass_kg = isfinite(c.prop_mass_kg) ? c.prop_mass_kg : 0;
	s->q.ambient_pa = isfinite(c.ambient_pa) ? c.ambient_pa : 0;
	if (c.grain[0]) {
		char why[200];
		s->q.has_grain = grain_parse(c.grain, &s->q.grain, why, sizeof(why)) == 0;
	}
	ad_strlcpy(s->qbuf, c.pressure_column, sizeof(s->qbuf));
	s->q.pressure_column = s->qbuf[0] ? s->qbuf : NULL;
	s->q.pressure_reference = refs[strcmp(c.pressure_reference, "absolute") == 0];
	return 0;
}

/* ---- a firing ------------------------------------------------------------ */

/* What the method needs and the source lacks: a message, or NULL. */
static const char *missing(const struct source *s)
{
	if (!(s->co.throat_m > 0))
		return "the throat diameter (?throat_mm=D, --throat-mm or the rig's [motor] throat_mm)";
	if (!(s->co.prop_mass_kg > 0))
		return "the propellant mass (?prop_mass_kg=KG, --prop-mass-kg or [motor] prop_mass_kg)";
	if (!s->co.has_grain)
		return "the grain (?grain=bates:..., --grain or [motor] grain)";
	return NULL;
}

/* Reads the record: the thrust and the chamber channel. */
static int load_source(const struct burnrate_cli *c, struct source *s, struct ad_error *err)
{
	const char *col = s->q.pressure_column ? s->q.pressure_column : c->ch.pressure_column;
	const char *unit = s->q.pressure_unit ? s->q.pressure_unit : c->ch.pressure_unit;
	static const char *extra[1];
	struct series_opts so = { .quantity = "force", .extra_columns = extra, .n_extra_columns = 1 };
	int rc;

	if ((rc = chamber_cli_probe(s->path, col, &s->src, err)) < 0)
		return rc;
	if (!s->src.found)
		return ad_error_set(err, AD_ERR_NOTFOUND,
				    "%s: no chamber channel (a run file's role = chamber channel, or "
				    "?pressure_column=NAME / --pressure-column NAME)", s->text);
	extra[0] = s->src.column;
	if ((rc = series_load(s->path, &so, &s->s, err)) < 0)
		return rc;
	s->loaded = 1;
	return chamber_cli_pressure_pa(s->s.table, &s->src, unit, &s->p_pa, err);
}

/* Thrust, chamber and the method's points of one source; 0 or an error in err. */
static int analyse_source(const struct burnrate_cli *c, struct source *s, struct ad_error *err)
{
	struct thrust_options to;
	struct burnrate_input in = { 0 };
	const char *lack;
	int rc;

	if ((rc = load_source(c, s, err)) < 0)
		return rc;
	chamber_cli_merge(&s->q, &c->ch, &s->src, &s->co, &s->exit_mm, &s->density);
	if ((lack = missing(s)))
		return ad_error_set(err, AD_ERR_ARG, "%s: the burn rate needs %s", s->text, lack);
	thrust_options_default(&to);
	to.prop_mass_kg = s->co.prop_mass_kg;
	if ((rc = thrust_analyse(s->s.t_s, s->s.v, s->s.n, &to, &s->tr, NULL, err)) < 0) {
		ad_error_prefix(err, "%s", s->text);
		return rc;
	}
	if (!(s->p_abs = malloc(s->s.n * sizeof(double))))
		return ad_error_set(err, AD_ERR_NOMEM, "out of memory");
	if ((rc = chamber_analyse(s->s.t_s, s->p_pa, s->s.n, s->tr.total_impulse_ns, &s->co, &s->ch,
				  s->p_abs, err)) < 0) {
		ad_error_prefix(err, "%s: pressure '%s'", s->text, s->src.column);
		return rc;
	}
	in.t_s = s->s.t_s;
	in.p_abs_pa = s->p_abs;
	in.n = s->s.n;
	in.ch = &s->ch;
	in.grain = s->co.grain;
	in.throat_m = s->co.throat_m;
	in.prop_mass_kg = s->co.prop_mass_kg;
	in.density_kg_m3 = s->density;
	in.steady_fraction = c->steady_fraction;
	if ((rc = burnrate_firing_analyse(&in, &s->f, err)) < 0)
		ad_error_prefix(err, "%s", s->text);
	return rc;
}

/* ---- the outputs ------------------------------------------------------------ */

/* The campaign's figures beside the fit: the density (sum m / sum V) and the mean c*. */
static void campaign(const struct source *s, size_t k, double *density, double *cstar)
{
	double m = 0, v = 0, cs = 0;

	for (size_t i = 0; i < k; i++) {
		m += s[i].co.prop_mass_kg;
		v += s[i].co.prop_mass_kg / s[i].f.density_kg_m3;
		cs += s[i].f.cstar_mps;
	}
	*density = m / v;
	*cstar = cs / (double)k;
}

static int print_json(const struct source *s, size_t k, const struct burnrate_fit *fit,
		      double density, const char *ric, const char *prop, int64_t prop_id)
{
	cJSON *o = cJSON_CreateObject(), *range, *tests, *sp;

	cli_json_num(o, "a", fit->a);
	cli_json_num(o, "n", fit->n);
	cli_json_num(o, "a_stderr", fit->a_stderr);
	cli_json_num(o, "n_stderr", fit->n_stderr);
	cJSON_AddStringToObject(o, "units", "r in m/s, P in Pa");
	range = cJSON_AddArrayToObject(o, "pressure_range_pa");
	cJSON_AddItemToArray(range, cJSON_CreateNumber(fit->p_lo_pa));
	cJSON_AddItemToArray(range, cJSON_CreateNumber(fit->p_hi_pa));
	cli_json_num(o, "density_kg_m3", density);
	tests = cJSON_AddArrayToObject(o, "tests");
	for (size_t i = 0; i < k; i++) {
		cJSON *t = cJSON_CreateObject(), *p, *r2;
		cJSON_AddStringToObject(t, "source", s[i].text);
		cli_json_num(t, "cstar_mps", s[i].f.cstar_mps);
		cli_json_num(t, "points", (double)s[i].f.n_points);
		p = cJSON_AddObjectToObject(t, "single_point");
		cli_json_num(p, "pressure_pa", s[i].f.sp_pressure_pa);
		cli_json_num(p, "burn_rate_mps", s[i].f.sp_burn_rate_mps);
		/* additions */
		cli_json_num(p, "web_m", s[i].f.web_m);
		cli_json_num(p, "web_time_s", s[i].f.sp_web_time_s);
		cli_json_num(p, "knee_s", s[i].f.sp_knee_s);
		cli_json_num(t, "thrust_coefficient", s[i].ch.thrust_coefficient);
		cli_json_num(t, "total_impulse_ns", s[i].tr.total_impulse_ns);
		cli_json_num(t, "throat_mm", s[i].co.throat_m * 1000.0);
		cli_json_num(t, "prop_mass_kg", s[i].co.prop_mass_kg);
		cli_json_num(t, "density_kg_m3", s[i].f.density_kg_m3);
		cli_json_num(t, "peak_pressure_pa", s[i].ch.peak_pressure_pa);
		cli_json_num(t, "average_pressure_pa", s[i].ch.average_pressure_pa);
		r2 = cJSON_AddArrayToObject(t, "pressure_range_pa");
		cJSON_AddItemToArray(r2, cJSON_CreateNumber(s[i].f.p_min_pa));
		cJSON_AddItemToArray(r2, cJSON_CreateNumber(s[i].f.p_max_pa));
		cJSON_AddItemToArray(tests, t);
	}
	/* additions */
	cli_json_num(o, "points", (double)fit->points);
	cli_json_num(o, "pressure_mid_pa", fit->p_mid_pa);
	cli_json_num(o, "burn_rate_mid_mps", fit->r_mid_mps);
	cli_json_num(o, "burn_rate_mid_stderr_mps", fit->r_mid_stderr_mps);
	cli_json_num(o, "cov_ln_a_n", fit->cov_ln_a_n);
	cli_json_str(o, "stderr_method", fit->stderr_method);
	cli_json_num(o, "residual_rms", fit->residual_rms);
	sp = cJSON_AddObjectToObject(o, "single_point_fit");
	cli_json_num(sp, "a", fit->sp_a);
	cli_json_num(sp, "n", fit->sp_n);
	cli_json_str(o, "ric", ric);
	if (prop) {
		cJSON *pj = cJSON_AddObjectToObject(o, "propellant");
		cJSON_AddStringToObject(pj, "name", prop);
		cli_json_id(pj, "id", prop_id);
	} else {
		cJSON_AddNullToObject(o, "propellant");
	}
	return cli_json_print(o, 0);
}

static void print_summary(const struct source *s, size_t k, const struct burnrate_fit *fit,
			  double density, int density_given)
{
	double a_in = fit->a * pow(BURNRATE_PSI_PA, fit->n) / BURNRATE_IN_M;
	double a_mm = fit->a * 1e3 * pow(1e6, fit->n);

	printf("burn-rate law r = a P^n (r in m/s, P absolute in Pa): %zu firing%s, %zu points\n", k,
	       k == 1 ? "" : "s", fit->points);
	printf("  a               %.6g +- %.3g m/(s Pa^n)\n", fit->a, fit->a_stderr);
	printf("  n               %.5f +- %.5f\n", fit->n, fit->n_stderr);
	printf("  that is         r = %.5g mm/s (P/MPa)^n; a = %.5g in/(s psi^n) (openMotor's GUI)\n",
	       a_mm, a_in);
	printf("  pressure range  %.4g .. %.4g MPa; at %.4g MPa r = %.5g +- %.2g mm/s\n",
	       fit->p_lo_pa * 1e-6, fit->p_hi_pa * 1e-6, fit->p_mid_pa * 1e-6, fit->r_mid_mps * 1e3,
	       fit->r_mid_stderr_mps * 1e3);
	printf("  standard errors %s (residual rms %.3g in ln r, lag-1 correlation %.2f)\n",
	       fit->stderr_method, fit->residual_rms, fit->residual_autocorr);
	printf("  density         %.6g kg/m^3 (%s)\n", density,
	       density_given ? "given" : "propellant mass / grain volume");
	for (size_t i = 0; i < k; i++) {
		const struct burnrate_firing *f = &s[i].f;
		printf("  %s\n", s[i].text);
		printf("    throat %.4g mm, c* %.5g m/s, C_F %.4g, %zu points at %.4g .. %.4g MPa\n",
		       s[i].co.throat_m * 1e3, f->cstar_mps, s[i].ch.thrust_coefficient, f->n_points,
		       f->p_min_pa * 1e-6, f->p_max_pa * 1e-6);
		printf("    single point  %.5g mm/s at %.4g MPa (web %.4g mm in %.4g s, knee at %.4g s)\n",
		       f->sp_burn_rate_mps * 1e3, f->sp_pressure_pa * 1e-6, f->web_m * 1e3,
		       f->sp_web_time_s, f->sp_knee_s);
	}
	if (isfinite(fit->sp_n))
		printf("  single points   fitted alike: a = %.6g, n = %.4f\n", fit->sp_a, fit->sp_n);
}

/*
 * Tics at 1, 1.2, 1.5, 2, 2.5, 3, ... 8 times a power of ten inside [lo, hi]: a log
 * axis narrower than a decade otherwise gets no label at all.
 */
static void log_tics(struct plot *p, const char *axis, double lo, double hi)
{
	static const double m[] = { 1, 1.2, 1.5, 2, 2.5, 3, 4, 5, 6, 7, 8 };
	char buf[1024];
	size_t len = (size_t)snprintf(buf, sizeof(buf), "set %stics (", axis);
	int any = 0;

	for (double dec = pow(10, floor(log10(lo))); dec <= hi && len + 40 < sizeof(buf); dec *= 10)
		for (size_t i = 0; i < AD_ARRAY_SIZE(m); i++) {
			double v = m[i] * dec;
			if (v >= lo && v <= hi)
				len += (size_t)snprintf(buf + len, sizeof(buf) - len, "%s%.6g", any++ ? ", " : "", v);
		}
	if (any) {
		snprintf(buf + len, sizeof(buf) - len, ")");
		plot_cmd(p, "%s", buf);
	}
}

/* The plot: every firing's points, its single point, the fitted law; log axes. */
static int make_plot(const char *out, const struct source *s, size_t k,
		     const struct burnrate_fit *fit, struct ad_error *err)
{
	struct plot *p;
	char cmd[32768], q[4200], q2[4200], title[600], qt[1300];
	double rmin = INFINITY, rmax = 0;
	size_t len;
	int rc = plot_new(out, &p, err);

	if (rc)
		return rc;
	len = (size_t)snprintf(cmd, sizeof(cmd), "plot");
	for (size_t i = 0; i < k && rc == 0; i++) {
		const struct burnrate_firing *f = &s[i].f;
		size_t step = f->n_points / BURNRATE_PLOT_POINTS + 1, m = 0;
		double rows[2 * (BURNRATE_PLOT_POINTS + 2)], sp[2];
		const char *d, *dsp;
		for (size_t j = 0; j < f->n_points && m <= BURNRATE_PLOT_POINTS; j += step, m++) {
			rows[2 * m] = f->p_pa[j] * 1e-6;
			rows[2 * m + 1] = f->r_mps[j] * 1e3;
		}
		sp[0] = f->sp_pressure_pa * 1e-6;
		sp[1] = f->sp_burn_rate_mps * 1e3;
		if ((rc = plot_data(p, rows, m, 2, &d, err)) || (rc = plot_data(p, sp, 1, 2, &dsp, err)))
			break;
		{
			/* the file's name and the throat: a source's whole text is too long for a key */
			const char *base = strrchr(s[i].path, '/');
			snprintf(title, sizeof(title), "%s, throat %.4g mm", base ? base + 1 : s[i].path,
				 s[i].co.throat_m * 1e3);
		}
		plot_quote(q, sizeof(q), d);
		plot_quote(q2, sizeof(q2), dsp);
		len += (size_t)snprintf(cmd + len, len < sizeof(cmd) ? sizeof(cmd) - len : 0,
					"%s %s using 1:2 with points pt 7 ps 0.3 lc %zu title %s, \\\n"
					"  %s using 1:2 with points pt 6 ps 2.5 lw 2 lc %zu notitle",
					i ? ", \\\n " : "", q, i + 1, plot_quote(qt, sizeof(qt), title), q2,
					i + 1);
		rmin = fmin(rmin, fmin(f->sp_burn_rate_mps, f->r_mps[0]));
		rmax = fmax(rmax, fmax(f->sp_burn_rate_mps, f->r_mps[f->n_points - 1]));
		for (size_t j = 0; j < f->n_points; j += step) {
			rmin = fmin(rmin, f->r_mps[j]);
			rmax = fmax(rmax, f->r_mps[j]);
		}
	}
	if (rc == 0) {
		double line[2 * 50];
		const char *d;
		for (int j = 0; j < 50; j++) {
			double pp = fit->p_lo_pa * pow(fit->p_hi_pa / fit->p_lo_pa, j / 49.0);
			line[2 * j] = pp * 1e-6;
			line[2 * j + 1] = fit->a * pow(pp, fit->n) * 1e3;
		}
		if ((rc = plot_data(p, line, 50, 2, &d, err)) == 0)
			snprintf(cmd + len, sizeof(cmd) - len,
				 ", \\\n  %s using 1:2 with lines lw 2 lc rgb '#000000' "
				 "title 'r = %.4g (P/MPa)^%.4f mm/s'", plot_quote(q, sizeof(q), d),
				 fit->a * 1e3 * pow(1e6, fit->n), fit->n);
	}
	if (rc == 0 && len + 200 >= sizeof(cmd))
		rc = ad_error_set(err, AD_ERR_ARG, "plot: too many sources for one plot command");
	if (rc == 0) {
		plot_cmd(p, "set logscale xy");
		plot_cmd(p, "set xrange [%.9g:%.9g]", fit->p_lo_pa * 1e-6 / 1.3, fit->p_hi_pa * 1e-6 * 1.3);
		plot_cmd(p, "set yrange [%.9g:%.9g]", rmin * 1e3 / 1.2, rmax * 1e3 * 1.2);
		log_tics(p, "x", fit->p_lo_pa * 1e-6 / 1.3, fit->p_hi_pa * 1e-6 * 1.3);
		log_tics(p, "y", rmin * 1e3 / 1.2, rmax * 1e3 * 1.2);
		plot_cmd(p, "set title 'burn rate, mass-flow method (dots) and single points (circles)'");
		plot_cmd(p, "set xlabel 'chamber pressure (MPa, absolute)'");
		plot_cmd(p, "set ylabel 'burn rate (mm/s)'");
		plot_cmd(p, "set grid xtics ytics mxtics mytics");
		plot_cmd(p, "set key top left noenhanced");
		plot_cmd(p, "%s", cmd);
		rc = plot_render(p, err);
	}
	plot_free(p);
	return rc;
}

/*
 * The rules of an output (common/outfile.h): none of the sources' files,
 * an existing file only with --force. *inputs is malloc'd (the caller
 * frees it); 0 or AD_ERR_NOMEM.
 */
static int output_opts(const struct burnrate_cli *c, const struct source *s, size_t k,
		       const char ***inputs, struct ad_out_opts *oo, struct ad_error *err)
{
	if (!(*inputs = calloc(k ? k : 1, sizeof(**inputs))))
		return ad_error_set(err, AD_ERR_NOMEM, "out of memory");
	for (size_t i = 0; i < k; i++)
		(*inputs)[i] = s[i].path;
	oo->flags = c->force ? AD_OUT_FORCE : 0;
	oo->inputs = *inputs;
	oo->n_inputs = k;
	return 0;
}

/* --ric: the fitted propellant with the K-th source's grain and nozzle. */
static int write_ric(const struct burnrate_cli *c, const struct source *s, size_t k,
		     const struct burnrate_fit *fit, double density, double cstar,
		     struct ad_error *err)
{
	const struct source *r;
	struct ric_motor m;
	double eps, cfi, losses;

	if ((size_t)c->ric_source > k)
		return ad_error_set(err, AD_ERR_ARG, "--ric-source %ld: there are %zu sources",
				    c->ric_source, k);
	r = &s[c->ric_source - 1];
	if (!(r->exit_mm > 0))
		return ad_error_set(err, AD_ERR_ARG,
				    "--ric needs the nozzle exit of %s (?exit_mm=D, --exit-mm or the rig's "
				    "[motor] exit_mm)", r->text);
	if (!isfinite(r->ch.thrust_coefficient))
		return ad_error_set(err, AD_ERR_ARG, "--ric: %s has no thrust coefficient", r->text);
	ric_motor_init(&m);
	ad_strlcpy(m.propellant_name, c->propellant ? c->propellant : "aerodaq burnrate fit",
		   sizeof(m.propellant_name));
	m.density_kg_m3 = density;
	m.a = fit->a;
	m.n = fit->n;
	m.p_min_pa = fit->p_lo_pa;
	m.p_max_pa = fit->p_hi_pa;
	m.gamma = c->gamma;
	m.molar_mass_g_mol = c->molar_mass;
	/* openMotor has no c* input: the temperature that gives the measured one (Sutton 3-32) */
	m.temperature_k = nozzle_temperature_of_cstar(c->gamma, cstar, c->molar_mass);
	m.grain = r->co.grain;
	m.throat_m = r->co.throat_m;
	m.exit_m = r->exit_mm / 1000.0;
	m.ambient_pa = r->ch.ambient_pa;
	/*
	 * The efficiency makes openMotor's C_F at this firing's mean pressure
	 * the measured one: openMotor's C_F = efficiency x divergence x throat
	 * loss x (0.99 C_F,ideal + 0.01) (its Nozzle.getAdjustedThrustCoeff).
	 */
	eps = pow(m.exit_m / m.throat_m, 2);
	cfi = nozzle_thrust_coefficient(m.gamma, eps, r->ch.average_pressure_pa, m.ambient_pa);
	losses = 0.5 * (1.0 + cos(m.div_angle_deg * AD_PI / 180.0)) * 0.99;
	m.efficiency = r->ch.thrust_coefficient / (losses * (0.99 * cfi + 0.01));
	{
		struct ad_out_opts oo;
		const char **inputs;
		int rc = output_opts(c, s, k, &inputs, &oo, err);
		if (rc == 0)
			rc = ric_write(c->ric_out, &m, &oo, err);
		free(inputs);
		return rc;
	}
}

/* --propellant: the law into the database. */
static int store_law(const struct burnrate_cli *c, struct store *st, const struct source *s,
		     size_t k, const struct burnrate_fit *fit, double density, double cstar,
		     const char *cmdline, int64_t *id, struct ad_error *err)
{
	struct store_propellant p;
	size_t len = 0;

	memset(&p, 0, sizeof(p));
	ad_strlcpy(p.name, c->propellant, sizeof(p.name));
	p.a = fit->a;
	p.n = fit->n;
	p.a_stderr = fit->a_stderr;
	p.n_stderr = fit->n_stderr;
	p.cov_ln_a_n = fit->cov_ln_a_n;
	p.p_min_pa = fit->p_lo_pa;
	p.p_max_pa = fit->p_hi_pa;
	p.density_kg_m3 = density;
	p.cstar_mps = cstar;
	for (size_t i = 0; i < k; i++) {
		len += (size_t)snprintf(p.sources + len, len < sizeof(p.sources) ? sizeof(p.sources) - len : 0,
					"%s%s", i ? "\n" : "", s[i].text);
		if (s[i].test_id && p.n_tests < STORE_PROPELLANT_MAX_TESTS)
			p.test_ids[p.n_tests++] = s[i].test_id;
	}
	if (len >= sizeof(p.sources))
		return ad_error_set(err, AD_ERR_ARG, "--propellant: the sources' names are too long to store");
	ad_strlcpy(p.command, cmdline, sizeof(p.command));
	return store_put_propellant(st, &p, c->force, id, err);
}

/* ---- the command ---------------------------------------------------------- */

/* Outputs refused before anything is written (an input, an existing file without --force): 0 or 2. */
static int check_outputs(const struct burnrate_cli *c, const struct source *s, size_t k)
{
	const char *outs[] = { c->ric_out, c->plot_out };
	struct ad_error err = CLI_ERROR;
	struct ad_out_opts oo;
	const char **inputs;
	int rc = output_opts(c, s, k, &inputs, &oo, &err);

	for (size_t o = 0; o < AD_ARRAY_SIZE(outs) && rc == 0; o++)
		if (outs[o])
			rc = ad_out_check(outs[o], &oo, &err);
	free(inputs);
	return rc < 0 ? cli_fail_err(&err) : 0;
}

/* Every source into s (parsed, resolved, analysed); 0 or the exit status. */
static int firings(const struct burnrate_cli *c, struct source *s, size_t k, struct store **st)
{
	struct ad_error err = CLI_ERROR;
	int rc;

	for (size_t i = 0; i < k; i++) {
		if (s[i].test_id) {
			if (!*st && (rc = cli_store_open(c->db, st)))
				return rc;
			if (resolve_test(&s[i], *st, &err) < 0)
				return cli_fail_err(&err);
		}
		if (analyse_source(c, &s[i], &err) < 0)
			return cli_fail_err(&err);
	}
	return 0;
}

/* The fit and every output; 0 or the exit status. */
static int results(const struct burnrate_cli *c, struct source *s, size_t k, struct store **st,
		   const char *cmdline)
{
	struct ad_error err = CLI_ERROR, plot_err = CLI_ERROR;
	struct burnrate_firing *f = calloc(k, sizeof(*f));
	struct burnrate_fit fit;
	double density, cstar;
	int64_t pid = 0;
	int rc, plot_rc = 0;

	if (!f)
		return cli_fail(1, "out of memory");
	for (size_t i = 0; i < k; i++)
		f[i] = s[i].f;
	rc = burnrate_fit(f, k, &fit, &err);
	free(f);
	if (rc < 0)
		return cli_fail_err(&err);
	campaign(s, k, &density, &cstar);
	if (c->ric_out && write_ric(c, s, k, &fit, density, cstar, &err) < 0)
		return cli_fail_err(&err);
	if (c->propellant) {
		if (!*st && (rc = cli_store_open(c->db, st)))
			return rc;
		if (store_law(c, *st, s, k, &fit, density, cstar, cmdline, &pid, &err) < 0)
			return cli_fail_err(&err);
	}
	if (c->plot_out)
		plot_rc = make_plot(c->plot_out, s, k, &fit, &plot_err);
	if (c->json) {
		rc = print_json(s, k, &fit, density, c->ric_out, c->propellant, pid);
	} else {
		print_summary(s, k, &fit, density, c->ch.density_kg_m3 > 0);
		if (c->ric_out)
			printf("  wrote           %s (openMotor 0.5 motor, the grain and nozzle of %s)\n",
			       c->ric_out, s[c->ric_source - 1].text);
		if (c->propellant)
			printf("  stored          propellant '%s' #%lld in %s\n", c->propellant,
			       (long long)pid, store_path(*st));
		if (c->plot_out && plot_rc == 0)
			printf("  plot            %s (script and data beside it)\n", c->plot_out);
	}
	return cli_plot_finish(plot_rc, &plot_err) ? CLI_PLOT_FAILED : rc;
}

int cmd_burnrate(int argc, char **argv)
{
	struct burnrate_cli c;
	struct cli_parsed p;
	struct source *s = NULL;
	struct store *st = NULL;
	char cmdline[2048];
	size_t k = 0;
	int rc;

	memset(&c, 0, sizeof(c));
	cli_command_line(argc, argv, cmdline, sizeof(cmdline));
	if ((rc = cli_parse(&spec_burnrate, argc, argv, &c, &p)))
		return rc;
	cli_install_log(c.verbose);
	k = (size_t)p.n_args;
	if (!(s = calloc(k, sizeof(*s)))) {
		cli_parsed_free(&p);
		return cli_fail(1, "out of memory");
	}
	for (size_t i = 0; i < k && rc == 0; i++)
		rc = parse_source(p.args[i], &s[i]);
	if (rc == 0)
		rc = firings(&c, s, k, &st);
	if (rc == 0)
		rc = check_outputs(&c, s, k);
	if (rc == 0)
		rc = results(&c, s, k, &st, cmdline);
	for (size_t i = 0; i < k; i++)
		source_free(&s[i]);
	free(s);
	if (st)
		store_close(st);
	cli_parsed_free(&p);
	return rc;
}

AD_COMMAND(burnrate, "a propellant's burn-rate law from static fires at several throats, .ric");
