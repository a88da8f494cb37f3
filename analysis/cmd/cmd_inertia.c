/*
 * cmd_inertia.c - `aerodaq inertia`: the moment of inertia I_L of model
 * plus balance from a torsion-wire (reference body) or bifilar-pendulum
 * period, given as a number or as a run file analysed for its period
 * (reference/dynamic-stability.md, "How Mandell measured them";
 * docs/stability.md for the derivations).
 */
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "analysis/cmd/cli.h"
#include "analysis/inertia.h"
#include "common/format/series.h"
#include "common/util.h"

int cmd_inertia(int argc, char **argv);

struct inertia_cli {
	double period_s, period_se, ref_period_s, ref_period_se, ref_kgm2, ref_se;
	double mass_kg, mass_se, spacing_m, spacing_se, length_m, length_se;
	const char *run, *ref_run;
	const char *angle_unit, *angle_col, *time_col, *time_unit;
	int json;
};

#define OFF(f) offsetof(struct inertia_cli, f)

static const struct cli_opt inertia_opts[] = {
	{ .name = "period-s", .type = CLI_NUMBER, .unit = "s", .min = 1e-4, .max = 1e5,
	  .off = OFF(period_s), .arg = "S", .group = 1,
	  .help = "the model's period (time ten periods and divide)",
	  .alias = { { "period" } } },
	{ .name = "run", .type = CLI_STRING, .off = OFF(run), .arg = "RUN", .group = 1,
	  .help = "or a recording of its oscillation, fitted for its natural period" },
	{ .name = "period-stderr-s", .type = CLI_NUMBER, .unit = "s", .min = 0, .max = 1e5,
	  .off = OFF(period_se), .arg = "S", .help = "standard uncertainty of --period-s",
	  .alias = { { "period-stderr" } } },
	CLI_OPTS_ANGLE_RECORD(struct inertia_cli),
	{ .name = "json", .type = CLI_FLAG, .off = OFF(json), .help = "one JSON object on stdout" },
};

static const struct cli_opt torsion_opts[] = {
	{ .name = "ref-inertia-kgm2", .type = CLI_NUMBER, .unit = "kg m^2", .min = 1e-12, .max = 1e6,
	  .off = OFF(ref_kgm2), .arg = "KGM2", .flags = CLI_REQUIRED,
	  .help = "the reference body's inertia I_s", .alias = { { "ref-inertia" } } },
	{ .name = "ref-inertia-stderr-kgm2", .type = CLI_NUMBER, .unit = "kg m^2", .min = 0,
	  .max = 1e6, .off = OFF(ref_se), .arg = "KGM2", .help = "its standard uncertainty",
	  .alias = { { "ref-inertia-stderr" } } },
	{ .name = "ref-period-s", .type = CLI_NUMBER, .unit = "s", .min = 1e-4, .max = 1e5,
	  .off = OFF(ref_period_s), .arg = "S", .group = 2, .help = "the reference body's period",
	  .alias = { { "ref-period" } } },
	{ .name = "ref-run", .type = CLI_STRING, .off = OFF(ref_run), .arg = "RUN", .group = 2,
	  .help = "or a recording of its oscillation" },
	{ .name = "ref-period-stderr-s", .type = CLI_NUMBER, .unit = "s", .min = 0, .max = 1e5,
	  .off = OFF(ref_period_se), .arg = "S", .help = "standard uncertainty of --ref-period-s",
	  .alias = { { "ref-period-stderr" } } },
};

static const struct cli_opt bifilar_opts[] = {
	{ .name = "mass-kg", .type = CLI_NUMBER, .unit = "kg", .min = 1e-6, .max = 1e5,
	  .off = OFF(mass_kg), .arg = "KG", .flags = CLI_REQUIRED, .help = "the mass hung",
	  .alias = { { "mass" } } },
	{ .name = "mass-stderr-kg", .type = CLI_NUMBER, .unit = "kg", .min = 0, .max = 1e5,
	  .off = OFF(mass_se), .arg = "KG", .help = "its standard uncertainty",
	  .alias = { { "mass-stderr" } } },
	{ .name = "spacing-m", .type = CLI_NUMBER, .unit = "m", .min = 1e-4, .max = 100,
	  .off = OFF(spacing_m), .arg = "M", .flags = CLI_REQUIRED,
	  .help = "the distance d between the two wires", .alias = { { "spacing" } } },
	{ .name = "spacing-stderr-m", .type = CLI_NUMBER, .unit = "m", .min = 0, .max = 100,
	  .off = OFF(spacing_se), .arg = "M", .help = "its standard uncertainty",
	  .alias = { { "spacing-stderr" } } },
	{ .name = "wire-length-m", .type = CLI_NUMBER, .unit = "m", .min = 1e-3, .max = 1000,
	  .off = OFF(length_m), .arg = "M", .flags = CLI_REQUIRED, .help = "the wires' length L",
	  .alias = { { "length" } } },
	{ .name = "wire-length-stderr-m", .type = CLI_NUMBER, .unit = "m", .min = 0, .max = 1000,
	  .off = OFF(length_se), .arg = "M", .help = "its standard uncertainty",
	  .alias = { { "length-stderr" } } },
};

static const struct cli_group inertia_groups[] = { { 1, NULL, 1, NULL } };
static const struct cli_group torsion_groups[] = { { 2, NULL, 1, NULL } };

static const struct cli_spec inertia_subs[] = {
	{ .name = "torsion", .max_args = 0, .opts = CLI_TABLE(torsion_opts),
	  .groups = CLI_TABLE(torsion_groups),
	  .summary = "the model (plus balance) and a reference body of known inertia I_s hang "
		     "in turn on the same wire; I_L = I_s (T_L / T_s)^2 (Mandell)" },
	{ .name = "bifilar", .max_args = 0, .opts = CLI_TABLE(bifilar_opts),
	  .summary = "the model hangs level on two parallel wires of length L a distance d "
		     "apart; twisting it about the vertical axis, I = m g d^2 T^2 / (16 pi^2 L)" },
};

static const struct cli_spec spec_inertia = {
	.name = "inertia",
	.usage = "inertia torsion --ref-inertia-kgm2 KGM2 (--ref-period-s S | --ref-run RUN)\n"
		 "                       (--period-s S | --run RUN) [OPTIONS]\n"
		 "inertia bifilar --mass-kg KG --spacing-m M --wire-length-m M\n"
		 "                       (--period-s S | --run RUN) [OPTIONS]",
	.about = "The moment of inertia I_L of model plus balance from a torsion-wire or\n"
		 "bifilar-pendulum period. A period is a number of seconds, or a run file\n"
		 "(run file or CSV/TSV with time and angle columns) whose oscillation is\n"
		 "fitted: the natural period 2 pi / w_n, w_n^2 = w_d^2 + D^2, is used.\n",
	.epilog = "Exit status: 0 ok, 2 bad input (missing or conflicting values, a record\n"
		  "without an oscillation to fit).\n",
	.opts = CLI_TABLE(inertia_opts),
	.groups = CLI_TABLE(inertia_groups),
	.subs = CLI_TABLE(inertia_subs),
	.sub_what = "method",
};

/* The period of the oscillation recorded in path (the first release, else all of it). */
static int period_of_run(const struct inertia_cli *c, const char *path, struct inertia_period *p,
			 struct ad_error *err)
{
	struct series s;
	struct series_opts so = { 0 };
	double rate_hz;
	int rc;

	so.quantity = "angle";
	so.value_unit = c->angle_unit;
	so.value_col = c->angle_col;
	so.time_col = c->time_col;
	so.time_unit = c->time_unit;
	if ((rc = series_load(path, &so, &s, err)))
		return rc;
	rate_hz = s.n > 1 ? (double)(s.n - 1) / (s.t_s[s.n - 1] - s.t_s[0]) : 0;
	rc = inertia_period_of_record(s.v, s.n, rate_hz, p, err);
	if (rc)
		ad_error_prefix(err, "%s", path);
	series_free(&s);
	return rc;
}

static int print_json(const struct inertia_cli *c, int torsion, const struct inertia_period *pl,
		      const struct inertia_period *ps, const struct inertia_value *v)
{
	cJSON *o = cJSON_CreateObject();

	cJSON_AddStringToObject(o, "method", torsion ? "torsion" : "bifilar");
	cJSON_AddNumberToObject(o, "inertia_kgm2", v->kgm2);
	cJSON_AddNumberToObject(o, "inertia_stderr_kgm2", v->stderr_kgm2);
	cJSON_AddNumberToObject(o, "period_s", pl->t_s);
	cJSON_AddNumberToObject(o, "period_stderr_s", pl->stderr_s);
	if (c->run)
		cJSON_AddStringToObject(o, "run", c->run);
	if (torsion) {
		cJSON_AddNumberToObject(o, "reference_inertia_kgm2", c->ref_kgm2);
		cJSON_AddNumberToObject(o, "reference_period_s", ps->t_s);
		cJSON_AddNumberToObject(o, "reference_period_stderr_s", ps->stderr_s);
		if (c->ref_run)
			cJSON_AddStringToObject(o, "reference_run", c->ref_run);
	} else {
		cJSON_AddNumberToObject(o, "mass_kg", c->mass_kg);
		cJSON_AddNumberToObject(o, "spacing_m", c->spacing_m);
		cJSON_AddNumberToObject(o, "length_m", c->length_m);
	}
	return cli_json_print(o, 1);
}

static void print_text(const struct inertia_cli *c, int torsion, const struct inertia_period *pl,
		       const struct inertia_period *ps, const struct inertia_value *v)
{
	printf("method: %s\n", torsion ? "torsion wire with a reference body" : "bifilar pendulum");
	printf("period: %.6g s%s", pl->t_s, c->run ? " (natural period fitted to " : "");
	if (c->run)
		printf("%s, +- %.2g s)", c->run, pl->stderr_s);
	printf("\n");
	if (torsion)
		printf("reference: I_s %.6g kg m^2, period %.6g s\n", c->ref_kgm2, ps->t_s);
	printf("inertia I_L: %.6g +- %.2g kg m^2  (%.5g g cm^2)\n", v->kgm2, v->stderr_kgm2,
	       v->kgm2 * 1e7);
	printf("use: aerodaq damping --inertia-kgm2 %.6g RUN, or [balance] inertia_kgm2 = %.6g\n",
	       v->kgm2, v->kgm2);
}

/* The two periods (numbers or fitted records) and I_L from them. */
static int measure(const struct inertia_cli *c, int torsion,
		   struct inertia_period *pl, struct inertia_period *ps, struct inertia_value *v,
		   struct ad_error *err)
{
	int rc;

	if (c->run && (rc = period_of_run(c, c->run, pl, err)))
		return rc;
	if (!torsion)
		return inertia_bifilar(c->mass_kg, c->mass_se, c->spacing_m, c->spacing_se, c->length_m,
				       c->length_se, pl, v, err);
	if (c->ref_run && (rc = period_of_run(c, c->ref_run, ps, err)))
		return rc;
	return inertia_torsion(c->ref_kgm2, c->ref_se, pl, ps, v, err);
}

int cmd_inertia(int argc, char **argv)
{
	struct inertia_cli c = { 0 };
	struct inertia_period pl = { 0 }, ps = { 0 };
	struct inertia_value v;
	struct cli_parsed p;
	struct ad_error err = CLI_ERROR;
	int rc, torsion;

	if ((rc = cli_parse(&spec_inertia, argc, argv, &c, &p)))
		return rc;
	torsion = strcmp(p.sub->name, "torsion") == 0;
	pl.t_s = c.period_s;
	pl.stderr_s = c.period_se;
	ps.t_s = c.ref_period_s;
	ps.stderr_s = c.ref_period_se;
	if (!cli_given(&p, "period-s") && !c.run)
		rc = cli_usage("give the model's period as --period-s S or --run RUN (one of them)");
	else if (torsion && !cli_given(&p, "ref-period-s") && !c.ref_run)
		rc = cli_usage("torsion: give the reference body's period as --ref-period-s S or "
			       "--ref-run RUN");
	else if ((rc = measure(&c, torsion, &pl, &ps, &v, &err)))
		rc = cli_fail_err(&err);
	else if (c.json)
		rc = print_json(&c, torsion, &pl, &ps, &v);
	else
		print_text(&c, torsion, &pl, &ps, &v);
	cli_parsed_free(&p);
	return rc;
}

AD_COMMAND(inertia, "moment of inertia I_L from a torsion-wire or bifilar-pendulum period");
