/*
 * cmd_inertia.c - `aerodaq inertia`: the moment of inertia I_L of model
 * plus balance from a torsion-wire (reference body) or bifilar-pendulum
 * period, given as a number or as a run file analysed for its period
 * (reference/dynamic-stability.md, "How Mandell measured them";
 * docs/stability.md for the derivations).
 */
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "analysis/oscill.h"
#include "analysis/cmd/cli.h"
#include "common/log.h"
#include "common/util.h"
#include "common/format/series.h"

int cmd_inertia(int argc, char **argv);
void help_inertia(FILE *out);

void help_inertia(FILE *out)
{
	fprintf(out,
		"Usage: aerodaq inertia torsion --ref-inertia KGM2 (--ref-period S | --ref-run RUN)\n"
		"                               (--period S | --run RUN) [OPTIONS]\n"
		"       aerodaq inertia bifilar --mass KG --spacing M --length M\n"
		"                               (--period S | --run RUN) [OPTIONS]\n"
		"\n"
		"torsion: the model (plus balance) and a reference body of known inertia I_s\n"
		"hang in turn on the same wire; I_L = I_s (T_L / T_s)^2 (Mandell).\n"
		"bifilar: the model hangs level on two parallel wires of length L a distance\n"
		"d apart; twisting it about the vertical axis, I = m g d^2 T^2 / (16 pi^2 L).\n"
		"\n"
		"A period is a number of seconds (time ten periods and divide), or a run\n"
		"file (run file or CSV/TSV with time and angle columns) whose oscillation is\n"
		"fitted: the natural period 2 pi / w_n, w_n^2 = w_d^2 + D^2, is used.\n"
		"\n"
		"Options:\n"
		"  --period S, --run RUN           the model's period\n"
		"  --ref-period S, --ref-run RUN   the reference body's (torsion)\n"
		"  --ref-inertia KGM2              the reference body's inertia (torsion)\n"
		"  --mass KG, --spacing M, --length M   bifilar: mass hung, wire spacing d,\n"
		"                                  wire length L\n"
		"  --period-stderr S, --ref-period-stderr S, --ref-inertia-stderr KGM2,\n"
		"  --mass-stderr KG, --spacing-stderr M, --length-stderr M   uncertainties\n"
		"  --angle-unit deg|rad, --angle-column C, --time-column C   for runs\n"
		"  --json                          one JSON object on stdout\n");
}

static double sq_(double v)
{
	return v * v;
}

struct period {
	double t_s, se_s;
	int from_run;
	double damping_per_s;
};

/* Natural period of the oscillation recorded in path (the first release, else the whole). */
static void period_of_run(const char *path, const char *aunit, const char *acol, const char *tcol,
			  struct period *p)
{
	struct series s;
	struct series_opts so = { 0 };
	struct ad_error err = CLI_ERROR;
	struct oscill_release *rel = NULL;
	struct oscill_result r;
	size_t nrel = 0, a = 0, b;
	double rate, wn;

	so.quantity = "angle";
	so.value_unit = aunit;
	so.value_col = acol;
	so.time_col = tcol;
	if (series_load(path, &so, &s, &err) < 0)
		cli_die_err(&err);
	if (s.n < 32)
		cli_die(2, "%s: %zu samples: too short for a period", path, s.n);
	rate = (double)(s.n - 1) / (s.t_s[s.n - 1] - s.t_s[0]);
	b = s.n;
	if (oscill_find_releases(s.v, s.n, rate, NULL, &rel, &nrel, &err) == 0 && nrel > 0) {
		a = rel[0].release;
		b = rel[0].end;
	}
	free(rel);
	if (oscill_analyse(s.v + a, b - a, rate, NULL, &r, &err) < 0) {
		ad_error_prefix(&err, "%s", path);
		cli_die_err(&err);
	}
	wn = hypot(r.omega_d_rad_s, r.damping_per_s);
	p->t_s = 2 * AD_PI / wn;
	/* d wn = (w dw + D dD) / wn; dT = T dwn / wn */
	p->se_s = p->t_s / (wn * wn) *
		  sqrt(sq_(r.omega_d_rad_s * r.omega_d_stderr_rad_s) +
		       sq_(r.damping_per_s * r.damping_stderr_per_s) +
		       2 * r.omega_d_rad_s * r.damping_per_s * r.cov_damping_omega);
	p->from_run = 1;
	p->damping_per_s = r.damping_per_s;
	oscill_result_free(&r);
	series_free(&s);
}

int cmd_inertia(int argc, char **argv)
{
	enum {
		O_PERIOD = 256, O_RUN, O_RPERIOD, O_RRUN, O_RINERTIA, O_MASS, O_SPACING, O_LENGTH,
		O_PSE, O_RPSE, O_RISE, O_MSE, O_SSE, O_LSE, O_AUNIT, O_ACOL, O_TCOL, O_JSON,
	};
	static const struct option lo[] = {
		{ "period", required_argument, NULL, O_PERIOD },
		{ "run", required_argument, NULL, O_RUN },
		{ "ref-period", required_argument, NULL, O_RPERIOD },
		{ "ref-run", required_argument, NULL, O_RRUN },
		{ "ref-inertia", required_argument, NULL, O_RINERTIA },
		{ "mass", required_argument, NULL, O_MASS },
		{ "spacing", required_argument, NULL, O_SPACING },
		{ "length", required_argument, NULL, O_LENGTH },
		{ "period-stderr", required_argument, NULL, O_PSE },
		{ "ref-period-stderr", required_argument, NULL, O_RPSE },
		{ "ref-inertia-stderr", required_argument, NULL, O_RISE },
		{ "mass-stderr", required_argument, NULL, O_MSE },
		{ "spacing-stderr", required_argument, NULL, O_SSE },
		{ "length-stderr", required_argument, NULL, O_LSE },
		{ "angle-unit", required_argument, NULL, O_AUNIT },
		{ "angle-column", required_argument, NULL, O_ACOL },
		{ "time-column", required_argument, NULL, O_TCOL },
		{ "json", no_argument, NULL, O_JSON },
		{ NULL, 0, NULL, 0 },
	};
	const char *run = NULL, *rrun = NULL, *aunit = NULL, *acol = NULL, *tcol = NULL, *mode;
	struct period pl = { 0 }, ps = { 0 };
	double is = 0, is_se = 0, m = 0, m_se = 0, d = 0, d_se = 0, L = 0, L_se = 0, I, rel2;
	int c, json = 0, torsion;

	pl.t_s = ps.t_s = -1;
	while ((c = getopt_long(argc, argv, "", lo, NULL)) != -1) {
		switch (c) {
		case O_PERIOD: pl.t_s = cli_double("--period", optarg, 1e-4, 1e5); break;
		case O_RUN: run = optarg; break;
		case O_RPERIOD: ps.t_s = cli_double("--ref-period", optarg, 1e-4, 1e5); break;
		case O_RRUN: rrun = optarg; break;
		case O_RINERTIA: is = cli_double("--ref-inertia", optarg, 1e-12, 1e6); break;
		case O_MASS: m = cli_double("--mass", optarg, 1e-6, 1e5); break;
		case O_SPACING: d = cli_double("--spacing", optarg, 1e-4, 100); break;
		case O_LENGTH: L = cli_double("--length", optarg, 1e-3, 1000); break;
		case O_PSE: pl.se_s = cli_double("--period-stderr", optarg, 0, 1e5); break;
		case O_RPSE: ps.se_s = cli_double("--ref-period-stderr", optarg, 0, 1e5); break;
		case O_RISE: is_se = cli_double("--ref-inertia-stderr", optarg, 0, 1e6); break;
		case O_MSE: m_se = cli_double("--mass-stderr", optarg, 0, 1e5); break;
		case O_SSE: d_se = cli_double("--spacing-stderr", optarg, 0, 100); break;
		case O_LSE: L_se = cli_double("--length-stderr", optarg, 0, 1000); break;
		case O_AUNIT:
			if (strcmp(optarg, "deg") != 0 && strcmp(optarg, "rad") != 0)
				cli_usage_error("--angle-unit: expected deg or rad, got '%s'", optarg);
			aunit = optarg;
			break;
		case O_ACOL: acol = optarg; break;
		case O_TCOL: tcol = optarg; break;
		case O_JSON: json = 1; break;
		default: cli_usage_error("unknown option");
		}
	}
	if (optind != argc - 1)
		cli_usage_error("expected the method: torsion or bifilar");
	mode = argv[optind];
	if (strcmp(mode, "torsion") == 0)
		torsion = 1;
	else if (strcmp(mode, "bifilar") == 0)
		torsion = 0;
	else
		cli_usage_error("method '%s': expected torsion or bifilar", mode);
	cli_install_log(0);
	if ((pl.t_s > 0) == (run != NULL))
		cli_usage_error("give the model's period as --period S or --run RUN (one of them)");
	if (run)
		period_of_run(run, aunit, acol, tcol, &pl);

	if (torsion) {
		if (!(is > 0))
			cli_usage_error("torsion: --ref-inertia KGM2 (the reference body's inertia) is required");
		if ((ps.t_s > 0) == (rrun != NULL))
			cli_usage_error("torsion: give the reference body's period as --ref-period S or --ref-run RUN");
		if (rrun)
			period_of_run(rrun, aunit, acol, tcol, &ps);
		/* same wire, same stiffness k: I = k (T / 2 pi)^2, so I_L / I_s = (T_L / T_s)^2 */
		I = is * sq_(pl.t_s / ps.t_s);
		rel2 = sq_(is_se / is) + sq_(2 * pl.se_s / pl.t_s) + sq_(2 * ps.se_s / ps.t_s);
	} else {
		if (!(m > 0) || !(d > 0) || !(L > 0))
			cli_usage_error("bifilar: --mass KG, --spacing M and --length M are required");
		if (d >= 2 * L)
			cli_die(2, "bifilar: spacing %g m with wires of %g m: not a small-angle pendulum", d, L);
		/*
		 * Wires a distance d apart: twisting by theta tilts each by
		 * (d/2) theta / L, each carries m g / 2, so the restoring moment
		 * is m g (d/2)^2 theta / L and I = m g d^2 T^2 / (16 pi^2 L).
		 */
		I = m * AD_G0 * d * d * pl.t_s * pl.t_s / (16 * AD_PI * AD_PI * L);
		rel2 = sq_(m_se / m) + sq_(2 * d_se / d) + sq_(L_se / L) + sq_(2 * pl.se_s / pl.t_s);
	}
	if (json) {
		cJSON *o = cJSON_CreateObject();
		char *txt;
		cJSON_AddStringToObject(o, "method", mode);
		cJSON_AddNumberToObject(o, "inertia_kgm2", I);
		cJSON_AddNumberToObject(o, "inertia_stderr_kgm2", I * sqrt(rel2));
		cJSON_AddNumberToObject(o, "period_s", pl.t_s);
		cJSON_AddNumberToObject(o, "period_stderr_s", pl.se_s);
		if (run)
			cJSON_AddStringToObject(o, "run", run);
		if (torsion) {
			cJSON_AddNumberToObject(o, "reference_inertia_kgm2", is);
			cJSON_AddNumberToObject(o, "reference_period_s", ps.t_s);
			cJSON_AddNumberToObject(o, "reference_period_stderr_s", ps.se_s);
			if (rrun)
				cJSON_AddStringToObject(o, "reference_run", rrun);
		} else {
			cJSON_AddNumberToObject(o, "mass_kg", m);
			cJSON_AddNumberToObject(o, "spacing_m", d);
			cJSON_AddNumberToObject(o, "length_m", L);
		}
		txt = cJSON_Print(o);
		puts(txt);
		free(txt);
		cJSON_Delete(o);
	} else {
		printf("method: %s\n", torsion ? "torsion wire with a reference body" : "bifilar pendulum");
		printf("period: %.6g s%s", pl.t_s, run ? " (natural period fitted to " : "");
		if (run)
			printf("%s, +- %.2g s)", run, pl.se_s);
		printf("\n");
		if (torsion)
			printf("reference: I_s %.6g kg m^2, period %.6g s\n", is, ps.t_s);
		printf("inertia I_L: %.6g +- %.2g kg m^2  (%.5g g cm^2)\n", I, I * sqrt(rel2), I * 1e7);
		printf("use: aerodaq damping --inertia %.6g RUN, or [balance] inertia_kgm2 = %.6g\n", I, I);
	}
	return 0;
}

AD_COMMAND(inertia, "moment of inertia I_L from a torsion-wire or bifilar-pendulum period");
