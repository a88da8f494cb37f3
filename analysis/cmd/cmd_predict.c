/*
 * cmd_predict.c - `aerodaq predict`: the closed-form flight prediction
 * of seed 000 (Gearhart 1992) for a motor and a vehicle, from the
 * database or given on the command line, with Cd fits, optimum mass, a
 * Cd sweep, Caporaso's approximation, a numerical comparison and the
 * dynamic stability along the flight (issue 6). The numbers come from
 * analysis/predict.c; this file parses, loads and prints.
 */
#include <getopt.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "common/format/motor.h"
#include "analysis/plot.h"
#include "analysis/predict.h"
#include "analysis/db/store.h"
#include "analysis/cmd/cli.h"
#include "common/log.h"
#include "common/util.h"

int cmd_predict(int argc, char **argv);
void help_predict(FILE *out);

#define MAX_DELAYS 16
#define MAX_SWEEP 10000
#define MAX_WARNINGS 16
/* ISA sea-level standard temperature, the reference of eq 19 (518.67 R). */
#define STANDARD_TEMP_F 59.0

enum {
	OPT_MOTOR = 256, OPT_ENG, OPT_RSE, OPT_THRUST, OPT_BURN, OPT_MMASS, OPT_PMASS,
	OPT_DELAYS, OPT_STATED, OPT_VEHICLE, OPT_MASS, OPT_DIAM, OPT_CD, OPT_K, OPT_INERTIA,
	OPT_K1, OPT_K2, OPT_NOZZLE, OPT_GUIDE, OPT_TEMPF, OPT_TEMPC, OPT_ALT, OPT_RHO, OPT_G,
	OPT_FIT, OPT_SAVE, OPT_OPT, OPT_SWEEP, OPT_PLOT, OPT_CAPORASO, OPT_NUMERIC,
	OPT_CTHRUST, OPT_CMASS, OPT_CRHO, OPT_JSON, OPT_DB,
};

static const struct option long_opts[] = {
	{ "motor", required_argument, NULL, OPT_MOTOR },
	{ "eng", required_argument, NULL, OPT_ENG },
	{ "rse", required_argument, NULL, OPT_RSE },
	{ "thrust", required_argument, NULL, OPT_THRUST },
	{ "burn-time", required_argument, NULL, OPT_BURN },
	{ "motor-mass", required_argument, NULL, OPT_MMASS },
	{ "prop-mass", required_argument, NULL, OPT_PMASS },
	{ "delays", required_argument, NULL, OPT_DELAYS },
	{ "stated", no_argument, NULL, OPT_STATED },
	{ "vehicle", required_argument, NULL, OPT_VEHICLE },
	{ "mass", required_argument, NULL, OPT_MASS },
	{ "diameter", required_argument, NULL, OPT_DIAM },
	{ "cd", required_argument, NULL, OPT_CD },
	{ "k", required_argument, NULL, OPT_K },
	{ "inertia", required_argument, NULL, OPT_INERTIA },
	{ "k1", required_argument, NULL, OPT_K1 },
	{ "k2", required_argument, NULL, OPT_K2 },
	{ "nozzle-cg", required_argument, NULL, OPT_NOZZLE },
	{ "guide-length", required_argument, NULL, OPT_GUIDE },
	{ "temp-f", required_argument, NULL, OPT_TEMPF },
	{ "temp-c", required_argument, NULL, OPT_TEMPC },
	{ "site-alt-m", required_argument, NULL, OPT_ALT },
	{ "rho", required_argument, NULL, OPT_RHO },
	{ "g", required_argument, NULL, OPT_G },
	{ "fit-cd", optional_argument, NULL, OPT_FIT },
	{ "save-cd", no_argument, NULL, OPT_SAVE },
	{ "optimize-mass", no_argument, NULL, OPT_OPT },
	{ "sweep", required_argument, NULL, OPT_SWEEP },
	{ "plot", required_argument, NULL, OPT_PLOT },
	{ "caporaso", no_argument, NULL, OPT_CAPORASO },
	{ "numeric", no_argument, NULL, OPT_NUMERIC },
	{ "const-thrust", no_argument, NULL, OPT_CTHRUST },
	{ "const-mass", no_argument, NULL, OPT_CMASS },
	{ "const-rho", no_argument, NULL, OPT_CRHO },
	{ "json", no_argument, NULL, OPT_JSON },
	{ "db", required_argument, NULL, OPT_DB },
	{ NULL, 0, NULL, 0 },
};

void help_predict(FILE *out)
{
	fprintf(out,
		"Usage: aerodaq predict MOTOR VEHICLE [SITE] [OPTIONS]\n\n"
		"Closed-form flight prediction (Gearhart 1992, seed 000 eqs 1-19): the\n"
		"article's table, Mach at burnout, optimum and nearest offered delay.\n\n"
		"Motor (exactly one):\n"
		"  --motor NAME          from the database (its curve: window impulse / 5 %%\n"
		"                        burn time; --stated: the published values)\n"
		"  --eng FILE, --rse FILE  a RASP / RockSim file (same reduction)\n"
		"  --thrust N --burn-time S --motor-mass KG --prop-mass KG   explicit\n"
		"  --delays LIST         offered delays, s (\"6-10-14\"); overrides the motor's\n"
		"Vehicle:\n"
		"  --vehicle NAME        from the database; the options below override it\n"
		"  --mass KG             empty mass (without motor)\n"
		"  --diameter M --cd X   maximum body diameter, drag coefficient\n"
		"  --k KG/M              fixed drag constant instead of (pi/8) rho Cd d^2\n"
		"  --inertia KGM2 --k1 M3 --k2 M4 [--nozzle-cg M] [--guide-length M]\n"
		"                        dynamic stability (I_L, C1/(q), C2/(rho V/2), nozzle\n"
		"                        exit aft of CG, launch guide)\n"
		"Site (default: standard day, 59 F at sea level, rho 1.225):\n"
		"  --temp-f F | --temp-c C, --site-alt-m M   density by eq 19\n"
		"  --rho KG/M3           density directly (temperature then only for Mach)\n"
		"  --g M/S2              gravity (default 9.80665)\n"
		"Analyses:\n"
		"  --fit-cd APOGEE_M     Cd from one tracked apogee\n"
		"  --fit-cd              least squares over the vehicle's stored flights\n"
		"  --save-cd             store that fitted Cd on the vehicle\n"
		"  --optimize-mass       empty mass of the highest apogee (k fixed)\n"
		"  --sweep cd=A:B:STEP   apogee vs Cd table (with --plot: Figure 1)\n"
		"  --plot OUT            altitude and velocity vs time (Figure 2); .png .svg\n"
		"                        .pdf .txt\n"
		"  --caporaso            Caporaso's approximation (seed 001) beside it\n"
		"  --numeric             numerical integration with the thrust curve, mass\n"
		"                        falling with burned impulse, rho(h); difference in %%\n"
		"  --const-thrust --const-mass --const-rho   the integrator with the closed\n"
		"                        form's assumptions, one by one\n"
		"  --json                one JSON object on stdout\n"
		"  --db PATH             database (default $AERODAQ_DB or ~/.local/share)\n\n"
		"Exit status: 0 ok; 2 bad or missing input, conflicting options, a rocket\n"
		"that does not lift off (F <= m g), an unreachable tracked apogee; 1 other\n"
		"failures (database, plot).\n");
}

/* Everything parsed from the command line; NAN = not given. */
struct args {
	const char *motor, *eng, *rse, *delays, *vehicle, *sweep, *plot, *db;
	double thrust, burn, mmass, pmass;
	double mass, diam, cd, k, inertia, k1, k2, nozzle, guide;
	double temp_f, site_alt, rho, g;
	int stated, fit_cd, save_cd, optimize, caporaso, numeric, json;
	int c_thrust, c_mass, c_rho;
	double fit_apogee;
};

/* The motor as the predictor needs it, whatever its source. */
struct motor_in {
	char name[160];
	char source[160];		/* how F and t_b were obtained */
	double thrust_n, burn_time_s, motor_mass_kg, prop_mass_kg;
	double delays[MAX_DELAYS];
	int n_delays;			/* 0: none offered (plugged or unknown) */
	char delay_text[64];
	struct motor_curve curve;	/* n == 0: no curve */
	double total_impulse_ns;
};

struct warnings {
	char text[MAX_WARNINGS][256];
	int n;
};

static void warn_add(struct warnings *w, const char *fmt, ...)
	__attribute__((format(printf, 2, 3)));
static void warn_add(struct warnings *w, const char *fmt, ...)
{
	va_list ap;

	if (w->n >= MAX_WARNINGS)
		return;
	va_start(ap, fmt);
	vsnprintf(w->text[w->n++], sizeof(w->text[0]), fmt, ap);
	va_end(ap);
}

static int given(double v)
{
	return !isnan(v);
}

/* A value that must be > 0 (positive) or >= 0, with the unit in the message. */
static double positive(const char *opt, const char *value, const char *unit)
{
	double v;

	if (ad_parse_double(value, &v) != 0)
		cli_usage_error("%s: expected a number, got '%s'", opt, value);
	if (!(v > 0.0))
		cli_usage_error("%s: must be > 0%s%s, got '%s'", opt, unit[0] ? " " : "", unit, value);
	return v;
}

static double nonnegative(const char *opt, const char *value, const char *unit)
{
	double v;

	if (ad_parse_double(value, &v) != 0)
		cli_usage_error("%s: expected a number, got '%s'", opt, value);
	if (!(v >= 0.0))
		cli_usage_error("%s: must be >= 0%s%s, got '%s'", opt, unit[0] ? " " : "", unit, value);
	return v;
}

static void parse_args(int argc, char **argv, struct args *a)
{
	int c;

	memset(a, 0, sizeof(*a));
	a->thrust = a->burn = a->mmass = a->pmass = NAN;
	a->mass = a->diam = a->cd = a->k = a->inertia = a->k1 = a->k2 = NAN;
	a->nozzle = a->guide = NAN;
	a->temp_f = a->site_alt = a->rho = a->g = a->fit_apogee = NAN;
	optind = 1;
	opterr = 0;
	while ((c = getopt_long(argc, argv, "", long_opts, NULL)) != -1) {
		switch (c) {
		case OPT_MOTOR: a->motor = optarg; break;
		case OPT_ENG: a->eng = optarg; break;
		case OPT_RSE: a->rse = optarg; break;
		case OPT_THRUST: a->thrust = positive("--thrust", optarg, "N"); break;
		case OPT_BURN: a->burn = positive("--burn-time", optarg, "s"); break;
		case OPT_MMASS: a->mmass = positive("--motor-mass", optarg, "kg"); break;
		case OPT_PMASS: a->pmass = nonnegative("--prop-mass", optarg, "kg"); break;
		case OPT_DELAYS: a->delays = optarg; break;
		case OPT_STATED: a->stated = 1; break;
		case OPT_VEHICLE: a->vehicle = optarg; break;
		case OPT_MASS: a->mass = nonnegative("--mass", optarg, "kg"); break;
		case OPT_DIAM: a->diam = positive("--diameter", optarg, "m"); break;
		case OPT_CD: a->cd = positive("--cd", optarg, ""); break;
		case OPT_K: a->k = positive("--k", optarg, "kg/m"); break;
		case OPT_INERTIA: a->inertia = positive("--inertia", optarg, "kg m^2"); break;
		case OPT_K1: a->k1 = cli_double("--k1", optarg, -1e9, 1e9); break;
		case OPT_K2: a->k2 = cli_double("--k2", optarg, -1e9, 1e9); break;
		case OPT_NOZZLE: a->nozzle = nonnegative("--nozzle-cg", optarg, "m"); break;
		case OPT_GUIDE: a->guide = positive("--guide-length", optarg, "m"); break;
		case OPT_TEMPF:
			if (given(a->temp_f))
				cli_usage_error("--temp-f and --temp-c conflict: give one temperature");
			a->temp_f = cli_double("--temp-f", optarg, -100, 200);
			break;
		case OPT_TEMPC:
			if (given(a->temp_f))
				cli_usage_error("--temp-f and --temp-c conflict: give one temperature");
			a->temp_f = cli_double("--temp-c", optarg, -73, 93) * 9.0 / 5.0 + 32.0;
			break;
		case OPT_ALT: a->site_alt = cli_double("--site-alt-m", optarg, -500, 10000); break;
		case OPT_RHO: a->rho = positive("--rho", optarg, "kg/m^3"); break;
		case OPT_G: a->g = positive("--g", optarg, "m/s^2"); break;
		case OPT_FIT:
			a->fit_cd = 1;
			/* "--fit-cd 3006" as well as "--fit-cd=3006" */
			if (!optarg && optind < argc && argv[optind][0] != '-') {
				double v;
				if (ad_parse_double(argv[optind], &v) == 0)
					optarg = argv[optind++];
			}
			if (optarg)
				a->fit_apogee = positive("--fit-cd", optarg, "m");
			break;
		case OPT_SAVE: a->save_cd = 1; break;
		case OPT_OPT: a->optimize = 1; break;
		case OPT_SWEEP: a->sweep = optarg; break;
		case OPT_PLOT: a->plot = optarg; break;
		case OPT_CAPORASO: a->caporaso = 1; break;
		case OPT_NUMERIC: a->numeric = 1; break;
		case OPT_CTHRUST: a->c_thrust = 1; break;
		case OPT_CMASS: a->c_mass = 1; break;
		case OPT_CRHO: a->c_rho = 1; break;
		case OPT_JSON: a->json = 1; break;
		case OPT_DB: a->db = optarg; break;
		case '?':
		default:
			if (optopt)
				cli_usage_error("unknown option or missing value near '%s'",
						argv[optind - 1]);
			cli_usage_error("unknown option '%s'", argv[optind - 1]);
		}
	}
	if (optind < argc)
		cli_usage_error("unexpected argument '%s'", argv[optind]);
}

/* Conflicts and missing inputs that need no file or database. */
static void check_args(const struct args *a)
{
	int explicit_any = given(a->thrust) || given(a->burn);
	int explicit_all = given(a->thrust) && given(a->burn) && given(a->mmass) && given(a->pmass);
	int sources = !!a->motor + !!a->eng + !!a->rse + !!explicit_any;

	if (sources == 0 && !given(a->mmass) && !given(a->pmass))
		cli_usage_error("no motor: give --motor NAME, --eng FILE, --rse FILE or "
				"--thrust N --burn-time S --motor-mass KG --prop-mass KG");
	if (sources > 1)
		cli_usage_error("conflicting motor options: give only one of --motor, --eng, "
				"--rse and --thrust/--burn-time");
	if (sources == 0 || (explicit_any && !explicit_all))
		cli_usage_error("explicit motor incomplete: --thrust, --burn-time, "
				"--motor-mass and --prop-mass are all needed");
	if (!explicit_any && (given(a->mmass) || given(a->pmass)))
		cli_usage_error("--motor-mass/--prop-mass belong to an explicit motor; the "
				"motor's own masses are used with --motor/--eng/--rse");
	if (a->stated && !a->motor)
		cli_usage_error("--stated applies to a database motor (--motor NAME)");
	if (!a->vehicle && !given(a->mass))
		cli_usage_error("missing --mass KG (empty mass without motor) or --vehicle NAME");
	if (given(a->rho) && given(a->site_alt))
		cli_usage_error("--rho and --site-alt-m conflict: give the density or the site");
	if (given(a->k) && (a->fit_cd || a->sweep))
		cli_usage_error("--k fixes the drag constant: it cannot be combined with "
				"--fit-cd or --sweep, which vary Cd");
	if (a->save_cd && !(a->fit_cd && a->vehicle))
		cli_usage_error("--save-cd needs --fit-cd with --vehicle NAME");
	if ((a->c_thrust || a->c_mass || a->c_rho) && !a->numeric)
		cli_usage_error("--const-thrust/--const-mass/--const-rho modify --numeric");
	if (a->fit_cd && !given(a->fit_apogee) && !a->vehicle)
		cli_usage_error("--fit-cd without an apogee needs --vehicle NAME with stored flights");
}

/* Reduces a curve to the closed form's F and t_b (5 % window, as `aerodaq thrust`). */
static void motor_from_curve(struct motor_in *m, const char *what)
{
	struct ad_error err = CLI_ERROR;
	double win;

	if (predict_curve_average(m->curve.t_s, m->curve.f_n, m->curve.n, &m->thrust_n,
				  &m->burn_time_s, &win, &m->total_impulse_ns, &err)) {
		ad_error_prefix(&err, "%s", what);
		cli_die_err(&err);
	}
	m->motor_mass_kg = m->curve.total_mass_kg;
	m->prop_mass_kg = m->curve.prop_mass_kg;
	snprintf(m->source, sizeof(m->source),
		 "curve: window impulse %.1f N s / 5 %% burn time", win);
	ad_strlcpy(m->delay_text, m->curve.delays, sizeof(m->delay_text));
}

static struct store *open_store(const struct args *a)
{
	struct store *st;
	struct ad_error err = CLI_ERROR;

	if (store_open(a->db, &st, &err))
		cli_die_err(&err);
	return st;
}

/* A database motor: its first curve unless --stated or it has none. */
static void motor_from_store(struct store *st, const struct store_motor *sm, int stated,
			     struct motor_in *m)
{
	struct ad_error err = CLI_ERROR;

	snprintf(m->name, sizeof(m->name), "%s %s", sm->manufacturer, sm->designation);
	if (!stated && sm->n_curves > 0) {
		if (store_load_curve(st, sm->id, 0, &m->curve, &err))
			cli_die_err(&err);
		motor_from_curve(m, m->name);
		/* the motor record's masses and delays are the published ones */
		if (sm->total_mass_kg > 0)
			m->motor_mass_kg = sm->total_mass_kg;
		if (sm->prop_mass_kg > 0)
			m->prop_mass_kg = sm->prop_mass_kg;
	} else {
		if (!(sm->average_thrust_n > 0) || !(sm->burn_time_s > 0))
			cli_die(2, "motor '%s' has no stated average thrust and burn time%s",
				m->name, sm->n_curves > 0 ? " (drop --stated to use its curve)"
							  : " and no thrust curve");
		m->thrust_n = sm->average_thrust_n;
		m->burn_time_s = sm->burn_time_s;
		m->motor_mass_kg = sm->total_mass_kg;
		m->prop_mass_kg = sm->prop_mass_kg;
		snprintf(m->source, sizeof(m->source), "stated average thrust and burn time");
	}
	if (!(m->motor_mass_kg > 0) || !(m->prop_mass_kg >= 0))
		cli_die(2, "motor '%s' has no total or propellant mass in the database", m->name);
	ad_strlcpy(m->delay_text, sm->delays, sizeof(m->delay_text));
}

static void load_motor(const struct args *a, struct store **st, struct motor_in *m)
{
	memset(m, 0, sizeof(*m));
	motor_curve_init(&m->curve);
	if (a->motor) {
		struct store_motor sm;
		struct ad_error err = CLI_ERROR;

		if (!*st)
			*st = open_store(a);
		if (store_find_motor(*st, a->motor, &sm, &err))
			cli_die_err(&err);
		motor_from_store(*st, &sm, a->stated, m);
	} else if (a->eng || a->rse) {
		struct ad_error err = CLI_ERROR;
		const char *path = a->eng ? a->eng : a->rse;
		int rc = a->eng ? motor_read_eng(path, 0, &m->curve, NULL, &err)
				: motor_read_rse(path, 0, &m->curve, NULL, &err);

		if (rc)
			cli_die_err(&err);
		snprintf(m->name, sizeof(m->name), "%s%s%s", m->curve.manufacturer,
			 m->curve.manufacturer[0] ? " " : "", m->curve.name);
		motor_from_curve(m, path);
	} else {
		m->thrust_n = a->thrust;
		m->burn_time_s = a->burn;
		m->motor_mass_kg = a->mmass;
		m->prop_mass_kg = a->pmass;
		snprintf(m->name, sizeof(m->name), "explicit motor");
		snprintf(m->source, sizeof(m->source), "given average thrust and burn time");
	}
	if (a->delays)
		ad_strlcpy(m->delay_text, a->delays, sizeof(m->delay_text));
	m->n_delays = predict_parse_delays(m->delay_text, m->delays, MAX_DELAYS);
	if (m->n_delays < 0)
		cli_die(2, "%s: delays '%s': expected a list like 6-10-14 (seconds) or P",
			a->delays ? "--delays" : m->name, m->delay_text);
}

/* The vehicle: database record (NAN = unknown) with the options over it. */
struct vehicle_in {
	struct store_vehicle v;
	int from_db;
};

static double pick(double opt, double db)
{
	return given(opt) ? opt : db;
}

static void load_vehicle(const struct args *a, struct store **st, struct vehicle_in *vi)
{
	memset(vi, 0, sizeof(*vi));
	if (a->vehicle) {
		struct ad_error err = CLI_ERROR;

		if (!*st)
			*st = open_store(a);
		if (store_find_vehicle(*st, a->vehicle, &vi->v, &err))
			cli_die_err(&err);
		vi->from_db = 1;
	} else {
		vi->v.cd = vi->v.diameter_m = vi->v.empty_mass_kg = NAN;
		vi->v.inertia_kgm2 = vi->v.k1_m3 = vi->v.k2_m4 = NAN;
		vi->v.nozzle_cg_m = vi->v.guide_length_m = NAN;
		snprintf(vi->v.name, sizeof(vi->v.name), "explicit vehicle");
	}
	vi->v.empty_mass_kg = pick(a->mass, vi->v.empty_mass_kg);
	vi->v.diameter_m = pick(a->diam, vi->v.diameter_m);
	vi->v.cd = pick(a->cd, vi->v.cd);
	vi->v.inertia_kgm2 = pick(a->inertia, vi->v.inertia_kgm2);
	vi->v.k1_m3 = pick(a->k1, vi->v.k1_m3);
	vi->v.k2_m4 = pick(a->k2, vi->v.k2_m4);
	vi->v.nozzle_cg_m = pick(a->nozzle, vi->v.nozzle_cg_m);
	vi->v.guide_length_m = pick(a->guide, vi->v.guide_length_m);
	if (!given(vi->v.empty_mass_kg))
		cli_die(2, "vehicle '%s' has no empty mass: give --mass KG", vi->v.name);
	if (!given(a->k) && !given(vi->v.diameter_m))
		cli_die(2, "missing body diameter: give --diameter M (or --k)");
	if (!given(a->k) && !a->fit_cd && !given(vi->v.cd))
		cli_die(2, "missing drag coefficient: give --cd X (or --fit-cd)");
}

struct site {
	double rho, temp_f, g;
	int temp_given;
	char text[160];
};

static void site_of(const struct args *a, struct site *s)
{
	s->temp_given = given(a->temp_f);
	s->temp_f = s->temp_given ? a->temp_f : STANDARD_TEMP_F;
	s->g = given(a->g) ? a->g : AD_G0;
	if (given(a->rho)) {
		s->rho = a->rho;
		snprintf(s->text, sizeof(s->text), "rho %.6g kg/m^3 (given)", s->rho);
	} else {
		double h = given(a->site_alt) ? a->site_alt : 0.0;
		s->rho = predict_density_eq19(s->temp_f, h);
		snprintf(s->text, sizeof(s->text), "rho %.6g kg/m^3 (eq 19: %.1f F, %.0f m%s)",
			 s->rho, s->temp_f, h, s->temp_given ? "" : ", standard day");
	}
}

/* Least squares over the vehicle's stored flights. */
struct flight_fit {
	struct predict_cd_fit fit;
	size_t n;
	struct store_flight *fl;
	double *cds;
	char (*motor_used)[160];	/* per flight: the motor its fit used */
};

/*
 * The motor of a flight known only by name: the name as recorded, then
 * without a delay suffix ("I65-15" -> "I65", "J125-P" -> "J125").
 */
static int find_flight_motor(struct store *st, const char *name, struct store_motor *sm)
{
	struct ad_error err = CLI_ERROR;
	char base[64];
	char *dash;

	if (store_find_motor(st, name, sm, &err) == 0)
		return 0;
	ad_strlcpy(base, name, sizeof(base));
	dash = strrchr(base, '-');
	if (!dash || dash == base)
		return -1;
	for (const char *c = dash + 1; *c; c++)
		if (!((*c >= '0' && *c <= '9') || *c == 'P' || *c == 'p'))
			return -1;
	*dash = '\0';
	return store_find_motor(st, base, sm, &err) == 0 ? 0 : -1;
}

static void fit_flights(const struct args *a, struct store *st, const struct vehicle_in *vi,
			const struct motor_in *cmd_motor, const struct site *cmd_site,
			struct flight_fit *ff, struct warnings *w)
{
	struct ad_error err = CLI_ERROR;
	struct predict_flight *pf;

	if (store_list_flights(st, vi->v.id, &ff->fl, &ff->n, &err))
		cli_die_err(&err);
	if (ff->n == 0)
		cli_die(2, "vehicle '%s' has no stored flights: give --fit-cd APOGEE_M",
			vi->v.name);
	pf = calloc(ff->n, sizeof(*pf));
	ff->cds = calloc(ff->n, sizeof(double));
	ff->motor_used = calloc(ff->n, sizeof(*ff->motor_used));
	if (!pf || !ff->cds || !ff->motor_used)
		cli_die(1, "out of memory");
	for (size_t i = 0; i < ff->n; i++) {
		const struct store_flight *f = &ff->fl[i];
		struct motor_in m;
		struct predict_input *in = &pf[i].in;

		memset(&m, 0, sizeof(m));
		motor_curve_init(&m.curve);
		if (f->motor_id > 0) {
			struct store_motor sm;
			if (store_get_motor(st, f->motor_id, &sm, &err))
				cli_die_err(&err);
			motor_from_store(st, &sm, a->stated, &m);
		} else {
			struct store_motor sm;
			if (find_flight_motor(st, f->motor_name, &sm) == 0) {
				motor_from_store(st, &sm, a->stated, &m);
			} else {
				/* not in the database: the command's motor, said so */
				m = *cmd_motor;
				motor_curve_init(&m.curve);	/* the curve is not owned here */
				warn_add(w, "flight %zu (%s): motor '%s' is not in the database; "
					 "fitted with the command's motor %s", i + 1, f->date,
					 f->motor_name, cmd_motor->name);
			}
		}
		ad_strlcpy(ff->motor_used[i], m.name, sizeof(ff->motor_used[i]));
		predict_input_init(in);
		in->thrust_n = m.thrust_n;
		in->burn_time_s = m.burn_time_s;
		in->motor_mass_kg = m.motor_mass_kg;
		in->prop_mass_kg = m.prop_mass_kg;
		in->empty_mass_kg = given(f->liftoff_mass_kg)
					    ? f->liftoff_mass_kg - m.motor_mass_kg
					    : vi->v.empty_mass_kg;
		in->diameter_m = given(f->diameter_m) ? f->diameter_m : vi->v.diameter_m;
		in->g_mps2 = cmd_site->g;
		/* the flight's own site by eq 19; unknown parts from the command's site */
		{
			double tf = given(f->site_temperature_c)
					    ? f->site_temperature_c * 9.0 / 5.0 + 32.0
					    : cmd_site->temp_f;
			double h = given(f->site_altitude_m) ? f->site_altitude_m
							     : (given(a->site_alt) ? a->site_alt : 0.0);
			in->rho_kg_m3 = (given(a->rho) && !given(f->site_temperature_c) &&
					 !given(f->site_altitude_m))
						? a->rho
						: predict_density_eq19(tf, h);
		}
		pf[i].apogee_m = f->apogee_m;
		pf[i].sigma_m = given(f->apogee_error_pct) ? f->apogee_error_pct / 100.0 * f->apogee_m
							   : 0.0;
		motor_curve_free(&m.curve);
	}
	if (predict_fit_cd_flights(pf, ff->n, &ff->fit, ff->cds, &err)) {
		free(pf);
		cli_die_err(&err);
	}
	free(pf);
}

/* Parses "cd=A:B:STEP". */
static size_t parse_sweep(const char *s, double *a, double *b, double *step)
{
	char buf[128], *p1, *p2;
	double n;

	if (strncmp(s, "cd=", 3) != 0)
		cli_usage_error("--sweep: expected cd=FROM:TO:STEP (only Cd can be swept), got '%s'", s);
	ad_strlcpy(buf, s + 3, sizeof(buf));
	p1 = strchr(buf, ':');
	p2 = p1 ? strchr(p1 + 1, ':') : NULL;
	if (!p1 || !p2)
		cli_usage_error("--sweep: expected cd=FROM:TO:STEP, got '%s'", s);
	*p1++ = '\0';
	*p2++ = '\0';
	if (ad_parse_double(buf, a) || ad_parse_double(p1, b) || ad_parse_double(p2, step))
		cli_usage_error("--sweep: expected numbers in cd=FROM:TO:STEP, got '%s'", s);
	if (!(*a > 0) || !(*b >= *a) || !(*step > 0))
		cli_usage_error("--sweep: need 0 < FROM <= TO and STEP > 0, got '%s'", s);
	n = floor((*b - *a) / *step + 1e-9) + 1;
	if (n > MAX_SWEEP)
		cli_usage_error("--sweep: %.0f points is more than %d", n, MAX_SWEEP);
	return (size_t)n;
}

struct stab_row {
	const char *where;
	double time_s, altitude_m;
	struct predict_stability_point p;
};

static double mass_flow_at(const struct motor_in *m, double t)
{
	/* mdot = m_prop F(t) / I_total (mass falls with burned impulse) */
	if (m->curve.n > 0)
		return m->prop_mass_kg * motor_thrust_at(&m->curve, t) / m->total_impulse_ns;
	return t <= m->burn_time_s ? m->prop_mass_kg / m->burn_time_s : 0.0;
}

static int stability_rows(const struct vehicle_in *vi, const struct motor_in *m,
			  const struct predict_input *in, const struct predict_result *r,
			  const struct predict_numeric_result *nr, struct stab_row *rows,
			  struct warnings *w)
{
	struct predict_stability_vehicle sv;
	struct ad_error err = CLI_ERROR;
	int n = 0;

	if (!given(vi->v.inertia_kgm2) || !given(vi->v.k1_m3) || !given(vi->v.k2_m4))
		return 0;
	sv.inertia_kgm2 = vi->v.inertia_kgm2;
	sv.k1_m3 = vi->v.k1_m3;
	sv.k2_m4 = vi->v.k2_m4;
	sv.nozzle_to_cg_m = given(vi->v.nozzle_cg_m) ? vi->v.nozzle_cg_m : 0.0;
	if (given(vi->v.guide_length_m)) {
		double t, v;
		if (predict_guide_exit(in, r, vi->v.guide_length_m, &t, &v, &err) == 0) {
			rows[n].where = "guide exit";
			rows[n].time_s = t;
			rows[n].altitude_m = vi->v.guide_length_m;
			if (predict_stability_at(&sv, v, in->rho_kg_m3, mass_flow_at(m, t),
						 &rows[n].p, &err))
				cli_die_err(&err);
			n++;
		} else {
			warn_add(w, "no stability at guide exit: %s", err.msg);
		}
	}
	/* density at altitude by eq 19's fit; the last burning instant's jet damping */
	rows[n].where = "burnout";
	rows[n].time_s = in->burn_time_s;
	rows[n].altitude_m = r->burnout_altitude_m;
	if (predict_stability_at(&sv, r->burnout_velocity_mps,
				 in->rho_kg_m3 * exp(-r->burnout_altitude_m / PREDICT_DENSITY_SCALE_M),
				 m->prop_mass_kg / m->burn_time_s, &rows[n].p, &err))
		cli_die_err(&err);
	n++;
	rows[n].where = "peak speed";
	if (nr) {
		rows[n].time_s = nr->max_velocity_time_s;
		rows[n].altitude_m = nr->max_velocity_altitude_m;
		if (predict_stability_at(&sv, nr->max_velocity_mps,
					 in->rho_kg_m3 * exp(-nr->max_velocity_altitude_m /
							     PREDICT_DENSITY_SCALE_M),
					 mass_flow_at(m, nr->max_velocity_time_s), &rows[n].p, &err))
			cli_die_err(&err);
	} else {
		rows[n] = rows[n - 1];	/* the closed form peaks at burnout */
		rows[n].where = "peak speed";
	}
	n++;
	for (int i = 0; i < n; i++)
		if (rows[i].p.band != PREDICT_BAND_OK)
			warn_add(w, "dynamic stability at %s: %s (damping ratio %.3f)", rows[i].where,
				 predict_band_name(rows[i].p.band), rows[i].p.damping_ratio);
	return n;
}

static int plot_figure2(const char *out, const struct predict_input *in,
			const struct predict_result *r, const struct predict_numeric_result *nr,
			const char *title, struct ad_error *err)
{
	enum { N = 400 };
	struct plot *p = NULL;
	double *rows = malloc(N * 3 * sizeof(double)), *nrows = NULL;
	const char *dat, *ndat = NULL;
	int rc;

	if (!rows)
		return ad_error_set(err, AD_ERR_NOMEM, "out of memory");
	for (int i = 0; i < N; i++) {
		double t = r->time_to_apogee_s * i / (N - 1);
		rows[3 * i] = t;
		predict_state_at(in, r, t, &rows[3 * i + 1], &rows[3 * i + 2]);
	}
	rc = plot_new(out, &p, err);
	if (!rc)
		rc = plot_data(p, rows, N, 3, &dat, err);
	if (!rc && nr && nr->n_samples > 0) {
		nrows = malloc(nr->n_samples * 3 * sizeof(double));
		if (!nrows) {
			rc = ad_error_set(err, AD_ERR_NOMEM, "out of memory");
		} else {
			for (size_t i = 0; i < nr->n_samples; i++) {
				nrows[3 * i] = nr->sample_t_s[i];
				nrows[3 * i + 1] = nr->sample_alt_m[i];
				nrows[3 * i + 2] = nr->sample_vel_mps[i];
			}
			rc = plot_data(p, nrows, nr->n_samples, 3, &ndat, err);
		}
	}
	if (!rc)
		rc = plot_cmd(p, "set title \"%s: altitude and velocity (Gearhart 1992, Figure 2)\"\n"
			      "set xlabel \"time from launch (s)\"\n"
			      "set ylabel \"altitude (m)\"\nset y2label \"velocity (m/s)\"\n"
			      "set ytics nomirror\nset y2tics\nset grid\nset key bottom center\n"
			      "set arrow from %g, graph 0 to %g, graph 1 nohead dashtype 2\n",
			      title, in->burn_time_s, in->burn_time_s);
	if (!rc) {
		if (ndat)
			rc = plot_cmd(p, "plot \"%s\" using 1:2 with lines lw 2 lc 1 title \"altitude, closed form\", "
				      "\"%s\" using 1:3 axes x1y2 with lines lw 2 lc 2 title \"velocity, closed form\", "
				      "\"%s\" using 1:2 with lines lw 2 lc 1 dashtype 2 title \"altitude, numeric\", "
				      "\"%s\" using 1:3 axes x1y2 with lines lw 2 lc 2 dashtype 2 title \"velocity, numeric\"\n",
				      dat, dat, ndat, ndat);
		else
			rc = plot_cmd(p, "plot \"%s\" using 1:2 with lines lw 2 lc 1 title \"altitude\", "
				      "\"%s\" using 1:3 axes x1y2 with lines lw 2 lc 2 title \"velocity\"\n",
				      dat, dat);
	}
	if (!rc)
		rc = plot_render(p, err);
	plot_free(p);
	free(rows);
	free(nrows);
	return rc;
}

static int plot_figure1(const char *out, const double *sweep, size_t n, double tracked,
			const char *title, struct ad_error *err)
{
	struct plot *p = NULL;
	const char *dat;
	int rc = plot_new(out, &p, err);

	if (!rc)
		rc = plot_data(p, sweep, n, 2, &dat, err);
	if (!rc)
		rc = plot_cmd(p, "set title \"%s: peak altitude vs drag coefficient (Gearhart 1992, Figure 1)\"\n"
			      "set xlabel \"drag coefficient Cd\"\nset ylabel \"peak altitude (m)\"\n"
			      "set grid\n", title);
	if (!rc && given(tracked))
		rc = plot_cmd(p, "set arrow from graph 0, first %g to graph 1, first %g nohead "
			      "dashtype 2\nset label \"tracked %.0f m\" at graph 0.02, first %g offset 0,0.7\n",
			      tracked, tracked, tracked, tracked);
	if (!rc)
		rc = plot_cmd(p, "plot \"%s\" using 1:2 with lines lw 2 title \"apogee (eq 18)\"\n", dat);
	if (!rc)
		rc = plot_render(p, err);
	plot_free(p);
	return rc;
}

static cJSON *json_num(cJSON *o, const char *key, double v)
{
	/* a value that is not known is null, never NaN */
	if (isfinite(v))
		return cJSON_AddNumberToObject(o, key, v);
	return cJSON_AddNullToObject(o, key);
}

/* A row "label  a  b  pct" with pct = (a / b - 1) * 100. */
static void print_pct(const char *label, double a, double b)
{
	printf("  %-24s %12.2f %12.2f %+9.1f %%\n", label, a, b, (a / b - 1.0) * 100.0);
}

/* Everything one run computed, for the printers. */
struct report {
	struct args a;
	struct motor_in m;
	struct vehicle_in vi;
	struct site site;
	struct predict_input in;
	struct predict_result r;
	struct predict_numeric_result nr;
	struct predict_caporaso cap;
	struct flight_fit ff;
	struct warnings w;
	struct stab_row stab[3];
	double sound, mach, delay, dep_alt, dep_vel, opt_mass, opt_apogee, fitted_cd;
	double *sweep;			/* n_sweep (cd, apogee) pairs */
	int opt_bound, have_numeric, n_stab;
	size_t n_sweep;
};

/* --json: one object, keys as issue 6 (docs/predict.md lists them all). */
static void print_json(const struct report *rp)
{
	cJSON *o = cJSON_CreateObject(), *arr, *x;
	char *s;

	cJSON_AddStringToObject(o, "motor", rp->m.name);
	cJSON_AddStringToObject(o, "motor_source", rp->m.source);
	cJSON_AddStringToObject(o, "vehicle", rp->vi.v.name);
	json_num(o, "thrust_n", rp->in.thrust_n);
	json_num(o, "burn_time_s", rp->in.burn_time_s);
	json_num(o, "motor_mass_kg", rp->in.motor_mass_kg);
	json_num(o, "prop_mass_kg", rp->in.prop_mass_kg);
	json_num(o, "empty_mass_kg", rp->in.empty_mass_kg);
	json_num(o, "diameter_m", rp->in.k_kg_per_m > 0 ? NAN : rp->in.diameter_m);
	if (!rp->a.fit_cd)
		json_num(o, "cd", rp->in.k_kg_per_m > 0 ? NAN : rp->in.cd);
	json_num(o, "g_mps2", rp->in.g_mps2);
	json_num(o, "temperature_f", rp->site.temp_f);
	json_num(o, "avg_boost_mass_kg", rp->r.avg_boost_mass_kg);
	json_num(o, "burnout_mass_kg", rp->r.burnout_mass_kg);
	json_num(o, "k_kg_per_m", rp->r.k_kg_per_m);
	json_num(o, "rho_kg_m3", rp->in.rho_kg_m3);
	json_num(o, "burnout_velocity_mps", rp->r.burnout_velocity_mps);
	json_num(o, "burnout_altitude_m", rp->r.burnout_altitude_m);
	json_num(o, "coast_time_s", rp->r.coast_time_s);
	json_num(o, "coast_height_m", rp->r.coast_height_m);
	json_num(o, "apogee_m", rp->r.apogee_m);
	json_num(o, "apogee_ft", rp->r.apogee_m / AD_FT_M);
	json_num(o, "time_to_apogee_s", rp->r.time_to_apogee_s);
	json_num(o, "speed_of_sound_mps", rp->sound);
	json_num(o, "burnout_mach", rp->mach);
	json_num(o, "thrust_to_weight", rp->r.thrust_to_weight);
	json_num(o, "optimum_delay_s", rp->r.coast_time_s);
	if (rp->m.n_delays > 0) {
		x = cJSON_AddObjectToObject(o, "nearest_delay");
		json_num(x, "delay_s", rp->delay);
		json_num(x, "deploy_time_s", rp->in.burn_time_s + rp->delay);
		json_num(x, "deploy_altitude_m", rp->dep_alt);
		json_num(x, "deploy_velocity_mps", rp->dep_vel);
	} else {
		cJSON_AddNullToObject(o, "nearest_delay");
	}
	if (rp->a.fit_cd) {
		json_num(o, "cd", rp->fitted_cd);
		if (!given(rp->a.fit_apogee)) {
			x = cJSON_AddObjectToObject(o, "cd_fit");
			json_num(x, "flights", (double)rp->ff.n);
			json_num(x, "cd_stderr", rp->ff.fit.cd_stderr);
			json_num(x, "cd_min", rp->ff.fit.cd_min);
			json_num(x, "cd_max", rp->ff.fit.cd_max);
			json_num(x, "cd_mean", rp->ff.fit.cd_mean);
			json_num(x, "cd_stddev", rp->ff.fit.cd_stddev);
			json_num(x, "rms_residual_m", rp->ff.fit.rms_residual_m);
			arr = cJSON_AddArrayToObject(x, "per_flight");
			for (size_t i = 0; i < rp->ff.n; i++) {
				cJSON *f = cJSON_CreateObject();
				cJSON_AddStringToObject(f, "date", rp->ff.fl[i].date);
				cJSON_AddStringToObject(f, "motor", rp->ff.fl[i].motor_name);
				cJSON_AddStringToObject(f, "motor_used", rp->ff.motor_used[i]);
				json_num(f, "apogee_m", rp->ff.fl[i].apogee_m);
				json_num(f, "cd", rp->ff.cds[i]);
				cJSON_AddItemToArray(arr, f);
			}
		}
	}
	if (rp->a.optimize) {
		json_num(o, "optimum_empty_mass_kg", rp->opt_mass);
		json_num(o, "optimum_apogee_m", rp->opt_apogee);
		cJSON_AddBoolToObject(o, "optimum_at_zero_mass", rp->opt_bound);
	}
	if (rp->n_sweep) {
		arr = cJSON_AddArrayToObject(o, "sweep");
		for (size_t i = 0; i < rp->n_sweep; i++) {
			cJSON *p = cJSON_CreateObject();
			json_num(p, "cd", rp->sweep[2 * i]);
			json_num(p, "apogee_m", rp->sweep[2 * i + 1]);
			cJSON_AddItemToArray(arr, p);
		}
	}
	if (rp->a.caporaso) {
		x = cJSON_AddObjectToObject(o, "caporaso");
		json_num(x, "burnout_velocity_mps", rp->cap.burnout_velocity);
		json_num(x, "burnout_altitude_m", rp->cap.burnout_altitude);
		json_num(x, "coast_height_m", rp->cap.coast_height);
		json_num(x, "coast_time_s", rp->cap.coast_time_s);
		json_num(x, "apogee_m", rp->cap.apogee);
	}
	if (rp->have_numeric) {
		x = cJSON_AddObjectToObject(o, "numeric");
		cJSON_AddStringToObject(x, "thrust",
					(rp->a.c_thrust || rp->m.curve.n == 0) ? "constant" : "curve");
		cJSON_AddStringToObject(x, "mass", rp->a.c_mass ? "constant" : "falling with impulse");
		cJSON_AddStringToObject(x, "density", rp->a.c_rho ? "constant" : "exp(-h/10243)");
		json_num(x, "apogee_m", rp->nr.apogee_m);
		json_num(x, "max_velocity_mps", rp->nr.max_velocity_mps);
		json_num(x, "max_velocity_time_s", rp->nr.max_velocity_time_s);
		json_num(x, "burnout_velocity_mps", rp->nr.burnout_velocity_mps);
		json_num(x, "burnout_altitude_m", rp->nr.burnout_altitude_m);
		json_num(x, "burnout_time_s", rp->nr.burnout_time_s);
		json_num(x, "time_to_apogee_s", rp->nr.time_to_apogee_s);
		json_num(x, "liftoff_time_s", rp->nr.liftoff_time_s);
		json_num(x, "closed_form_difference_pct", (rp->r.apogee_m / rp->nr.apogee_m - 1) * 100);
	}
	if (rp->n_stab) {
		arr = cJSON_AddArrayToObject(o, "stability");
		for (int i = 0; i < rp->n_stab; i++) {
			cJSON *p = cJSON_CreateObject();
			cJSON_AddStringToObject(p, "point", rp->stab[i].where);
			json_num(p, "time_s", rp->stab[i].time_s);
			json_num(p, "altitude_m", rp->stab[i].altitude_m);
			json_num(p, "speed_mps", rp->stab[i].p.speed_mps);
			json_num(p, "rho_kg_m3", rp->stab[i].p.rho_kg_m3);
			json_num(p, "c1_nm_per_rad", rp->stab[i].p.c1_nm_per_rad);
			json_num(p, "c2_nms_per_rad", rp->stab[i].p.c2_nms_per_rad);
			json_num(p, "c2_jet_nms_per_rad", rp->stab[i].p.c2_jet_nms_per_rad);
			json_num(p, "natural_frequency_rad_s", rp->stab[i].p.natural_freq_rad_s);
			json_num(p, "natural_frequency_hz", rp->stab[i].p.natural_freq_hz);
			json_num(p, "damping_ratio", rp->stab[i].p.damping_ratio);
			cJSON_AddStringToObject(p, "band", predict_band_name(rp->stab[i].p.band));
			cJSON_AddItemToArray(arr, p);
		}
	}
	arr = cJSON_AddArrayToObject(o, "warnings");
	for (int i = 0; i < rp->w.n; i++)
		cJSON_AddItemToArray(arr, cJSON_CreateString(rp->w.text[i]));
	s = cJSON_PrintUnformatted(o);
	if (!s)
		cli_die(1, "out of memory");
	puts(s);
	free(s);
	cJSON_Delete(o);
}

/* The article's table and the requested blocks. */
static void print_text(const struct report *rp)
{
	printf("%s on %s (closed form: Gearhart 1992, seed 000 eqs 1-19)\n", rp->vi.v.name, rp->m.name);
	printf("  motor: F %.4g N, t_b %.4g s (%s), motor %.4g kg, propellant %.4g kg\n",
	       rp->in.thrust_n, rp->in.burn_time_s, rp->m.source, rp->in.motor_mass_kg,
	       rp->in.prop_mass_kg);
	if (rp->in.k_kg_per_m > 0)
		printf("  vehicle: empty %.4g kg, k %.6g kg/m (given)\n", rp->in.empty_mass_kg,
		       rp->in.k_kg_per_m);
	else
		printf("  vehicle: empty %.4g kg, d %.4g m, Cd %.5g%s\n", rp->in.empty_mass_kg,
		       rp->in.diameter_m, rp->in.cd, rp->a.fit_cd ? " (fitted)" : "");
	printf("  site: %s, g %.6g m/s^2, speed of sound %.1f m/s (%.1f F%s)\n", rp->site.text,
	       rp->in.g_mps2, rp->sound, rp->site.temp_f, rp->site.temp_given ? "" : ", standard day");
	if (rp->a.fit_cd) {
		if (given(rp->a.fit_apogee)) {
			printf("\n  Cd fitted to the tracked apogee %.1f m: %.5f\n", rp->a.fit_apogee,
			       rp->fitted_cd);
		} else {
			printf("\n  Cd by least squares over %zu flight%s: %.5f", rp->ff.n,
			       rp->ff.n == 1 ? "" : "s", rp->ff.fit.cd);
			if (rp->ff.n >= 2)
				printf(" +- %.5f (single flights %.5f .. %.5f, sd %.5f)",
				       rp->ff.fit.cd_stderr, rp->ff.fit.cd_min, rp->ff.fit.cd_max,
				       rp->ff.fit.cd_stddev);
			else if (rp->ff.fit.cd_stderr > 0)
				printf(" +- %.5f (from the tracking error)", rp->ff.fit.cd_stderr);
			printf(", rms residual %.1f m\n", rp->ff.fit.rms_residual_m);
			for (size_t i = 0; i < rp->ff.n; i++)
				printf("    %-12s %-16s apogee %8.1f m  Cd %.5f  (motor %s)\n",
				       rp->ff.fl[i].date, rp->ff.fl[i].motor_name, rp->ff.fl[i].apogee_m,
				       rp->ff.cds[i], rp->ff.motor_used[i]);
		}
		if (rp->a.save_cd)
			printf("  stored on vehicle '%s'\n", rp->vi.v.name);
	}
	printf("\n");
	printf("  %-26s %12.4f kg\n", "average boost mass", rp->r.avg_boost_mass_kg);
	printf("  %-26s %12.4f kg\n", "burnout mass", rp->r.burnout_mass_kg);
	printf("  %-26s %12.6g kg/m\n", "k", rp->r.k_kg_per_m);
	printf("  %-26s %12.1f m/s\n", "burnout velocity", rp->r.burnout_velocity_mps);
	printf("  %-26s %12.1f m\n", "burnout altitude", rp->r.burnout_altitude_m);
	printf("  %-26s %12.2f s\n", "coast time", rp->r.coast_time_s);
	printf("  %-26s %12.1f m  (%.0f ft)\n", "apogee", rp->r.apogee_m, rp->r.apogee_m / AD_FT_M);
	printf("  %-26s %12.2f s\n", "time to apogee", rp->r.time_to_apogee_s);
	printf("  %-26s %12.3f\n", "Mach at burnout", rp->mach);
	printf("  %-26s %12.2f\n", "thrust-to-weight", rp->r.thrust_to_weight);
	printf("  %-26s %12.1f s\n", "optimum delay", rp->r.coast_time_s);
	if (rp->m.n_delays > 0)
		printf("  %-26s %12.0f s: at %.1f s, %.1f m, %.1f m/s %s\n",
		       "nearest offered delay", rp->delay, rp->in.burn_time_s + rp->delay, rp->dep_alt,
		       fabs(rp->dep_vel), rp->dep_vel >= 0 ? "rising" : "falling");
	else
		printf("  %-26s %12s\n", "nearest offered delay",
		       rp->m.delay_text[0] ? "none (plugged)" : "none known (--delays LIST)");
	if (rp->a.optimize)
		printf("\n  optimum empty mass %.4f kg%s: apogee %.1f m (k fixed)\n", rp->opt_mass,
		       rp->opt_bound ? " (the lightest airframe: the bound)" : "", rp->opt_apogee);
	if (rp->n_sweep) {
		printf("\n  %8s %12s %12s\n", "Cd", "apogee (m)", "apogee (ft)");
		for (size_t i = 0; i < rp->n_sweep; i++)
			printf("  %8.4f %12.1f %12.0f\n", rp->sweep[2 * i], rp->sweep[2 * i + 1],
			       rp->sweep[2 * i + 1] / AD_FT_M);
	}
	if (rp->a.caporaso) {
		printf("\n  Caporaso (seed 001; approximate, see docs/predict.md)\n");
		printf("  %-24s %12s %12s %10s\n", "", "Caporaso", "Gearhart", "Cap/Gea");
		print_pct("burnout velocity (m/s)", rp->cap.burnout_velocity, rp->r.burnout_velocity_mps);
		print_pct("burnout altitude (m)", rp->cap.burnout_altitude, rp->r.burnout_altitude_m);
		print_pct("coast time (s)", rp->cap.coast_time_s, rp->r.coast_time_s);
		print_pct("apogee (m)", rp->cap.apogee, rp->r.apogee_m);
	}
	if (rp->have_numeric) {
		printf("\n  numeric (GSL rk8pd): thrust %s, mass %s, density %s\n",
		       rp->a.c_thrust	   ? "constant"
		       : rp->m.curve.n == 0 ? "constant (no curve)"
					    : "from the curve",
		       rp->a.c_mass ? "constant (closed form's)" : "falling with burned impulse",
		       rp->a.c_rho ? "constant" : "exp(-h/10243)");
		printf("  %-24s %12s %12s %10s\n", "", "closed form", "numeric", "cf/num");
		print_pct("apogee (m)", rp->r.apogee_m, rp->nr.apogee_m);
		print_pct("burnout velocity (m/s)", rp->r.burnout_velocity_mps, rp->nr.burnout_velocity_mps);
		print_pct("max velocity (m/s)", rp->r.burnout_velocity_mps, rp->nr.max_velocity_mps);
		print_pct("time to apogee (s)", rp->r.time_to_apogee_s, rp->nr.time_to_apogee_s);
	}
	if (rp->n_stab) {
		printf("\n  dynamic stability (Mandell; OpenRocket's damping bands)\n");
		printf("  %-11s %7s %8s %8s %10s %10s %8s %7s  %s\n", "point", "t (s)", "V (m/s)",
		       "rho", "C1 (N m)", "C2 (N m s)", "f_n (Hz)", "zeta", "band");
		for (int i = 0; i < rp->n_stab; i++)
			printf("  %-11s %7.2f %8.1f %8.4f %10.4g %10.4g %8.2f %7.4f  %s\n",
			       rp->stab[i].where, rp->stab[i].time_s, rp->stab[i].p.speed_mps,
			       rp->stab[i].p.rho_kg_m3, rp->stab[i].p.c1_nm_per_rad,
			       rp->stab[i].p.c2_nms_per_rad, rp->stab[i].p.natural_freq_hz,
			       rp->stab[i].p.damping_ratio, predict_band_name(rp->stab[i].p.band));
		if (!rp->have_numeric)
			printf("  (the closed form peaks at burnout; --numeric gives the curve's "
			       "peak speed)\n");
	}
	fflush(stdout);
}

int cmd_predict(int argc, char **argv)
{
	struct report rep;
	struct store *st = NULL;
	struct ad_error err = CLI_ERROR;
	double sw_a = 0, sw_b = 0, sw_s = 0;
	int rc;

	memset(&rep, 0, sizeof(rep));
	rep.delay = rep.dep_alt = rep.dep_vel = NAN;
	rep.opt_mass = rep.opt_apogee = rep.fitted_cd = NAN;
	cli_install_log(0);
	parse_args(argc, argv, &rep.a);
	check_args(&rep.a);
	if (rep.a.sweep)
		rep.n_sweep = parse_sweep(rep.a.sweep, &sw_a, &sw_b, &sw_s);
	load_motor(&rep.a, &st, &rep.m);
	load_vehicle(&rep.a, &st, &rep.vi);
	site_of(&rep.a, &rep.site);

	predict_input_init(&rep.in);
	rep.in.thrust_n = rep.m.thrust_n;
	rep.in.burn_time_s = rep.m.burn_time_s;
	rep.in.motor_mass_kg = rep.m.motor_mass_kg;
	rep.in.prop_mass_kg = rep.m.prop_mass_kg;
	rep.in.empty_mass_kg = rep.vi.v.empty_mass_kg;
	rep.in.diameter_m = given(rep.vi.v.diameter_m) ? rep.vi.v.diameter_m : 0.0;
	rep.in.cd = given(rep.vi.v.cd) ? rep.vi.v.cd : 0.0;
	rep.in.k_kg_per_m = given(rep.a.k) ? rep.a.k : 0.0;
	rep.in.rho_kg_m3 = rep.site.rho;
	rep.in.g_mps2 = rep.site.g;

	/* Cd from flights first: everything else is then for the fitted Cd */
	if (rep.a.fit_cd) {
		if (given(rep.a.fit_apogee)) {
			if (predict_fit_cd(&rep.in, rep.a.fit_apogee, &rep.fitted_cd, &err))
				cli_die_err(&err);
		} else {
			fit_flights(&rep.a, st, &rep.vi, &rep.m, &rep.site, &rep.ff, &rep.w);
			rep.fitted_cd = rep.ff.fit.cd;
		}
		rep.in.cd = rep.fitted_cd;
	}
	if (predict_closed_form(&rep.in, &rep.r, &err))
		cli_die_err(&err);

	rep.sound = predict_speed_of_sound(predict_fahrenheit_to_kelvin(rep.site.temp_f));
	rep.mach = rep.r.burnout_velocity_mps / rep.sound;
	if (rep.mach > PREDICT_MACH_LIMIT)
		warn_add(&rep.w, "Mach %.2f at burnout is above %.1f: constant Cd is no longer valid "
			 "(the transonic drag rise is not modelled, the apogee is optimistic)",
			 rep.mach, PREDICT_MACH_LIMIT);
	if (rep.r.warnings & PREDICT_WARN_LOW_TW)
		warn_add(&rep.w, "thrust-to-weight %.2f is below %.0f: slow off the launch guide",
			 rep.r.thrust_to_weight, PREDICT_MIN_THRUST_TO_WEIGHT);
	if (rep.r.warnings & PREDICT_WARN_STICKS)
		warn_add(&rep.w, "average thrust %.1f N does not exceed the launch weight %.1f N: the "
			 "closed form flies on the average mass, the real rocket may not leave the pad",
			 rep.in.thrust_n, rep.r.launch_mass_kg * rep.in.g_mps2);
	if (rep.m.n_delays > 0)
		predict_nearest_delay(&rep.in, &rep.r, rep.m.delays, (size_t)rep.m.n_delays,
				      &rep.delay, &rep.dep_alt, &rep.dep_vel);
	if (rep.a.optimize) {
		if (predict_optimum_mass(&rep.in, &rep.opt_mass, &rep.opt_apogee, &rep.opt_bound,
					 &err))
			cli_die_err(&err);
	}
	if (rep.n_sweep) {
		rep.sweep = malloc(rep.n_sweep * 2 * sizeof(double));
		if (!rep.sweep)
			cli_die(1, "out of memory");
		for (size_t i = 0; i < rep.n_sweep; i++) {
			struct predict_input s = rep.in;
			struct predict_result sr;
			s.cd = sw_a + sw_s * (double)i;
			if (predict_closed_form(&s, &sr, &err))
				cli_die_err(&err);
			rep.sweep[2 * i] = s.cd;
			rep.sweep[2 * i + 1] = sr.apogee_m;
		}
	}
	if (rep.a.caporaso) {
		if (predict_caporaso(rep.in.thrust_n, rep.r.avg_boost_mass_kg, rep.r.burnout_mass_kg,
				     rep.r.k_kg_per_m, rep.in.burn_time_s, rep.in.g_mps2, &rep.cap, &err))
			cli_die_err(&err);
	}
	if (rep.a.numeric) {
		struct predict_numeric_options o;
		predict_numeric_options_init(&o);
		if (rep.a.c_thrust || rep.m.curve.n == 0) {
			o.thrust_model = PREDICT_THRUST_CONSTANT;
		} else {
			o.curve_t_s = rep.m.curve.t_s;
			o.curve_f_n = rep.m.curve.f_n;
			o.curve_n = rep.m.curve.n;
		}
		o.constant_mass = rep.a.c_mass;
		o.constant_density = rep.a.c_rho;
		o.record_steps = rep.a.plot && !rep.a.sweep;
		if (predict_numeric(&rep.in, &o, &rep.nr, &err))
			cli_die_err(&err);
		rep.have_numeric = 1;
		if (rep.nr.max_velocity_mps / rep.sound > PREDICT_MACH_LIMIT &&
		    rep.mach <= PREDICT_MACH_LIMIT)
			warn_add(&rep.w, "numeric peak speed Mach %.2f is above %.1f: constant Cd is no "
				 "longer valid", rep.nr.max_velocity_mps / rep.sound, PREDICT_MACH_LIMIT);
	}
	rep.n_stab = stability_rows(&rep.vi, &rep.m, &rep.in, &rep.r,
				    rep.have_numeric ? &rep.nr : NULL, rep.stab, &rep.w);

	if (rep.a.save_cd) {
		char how[128];
		if (given(rep.a.fit_apogee))
			snprintf(how, sizeof(how), "flight fit (one apogee, %.0f m)", rep.a.fit_apogee);
		else
			snprintf(how, sizeof(how), "flight fit (%zu flight%s, rms %.1f m)", rep.ff.n,
				 rep.ff.n == 1 ? "" : "s", rep.ff.fit.rms_residual_m);
		if (store_set_vehicle_cd(st, rep.vi.v.id, rep.fitted_cd, how, &err))
			cli_die_err(&err);
	}

	if (rep.a.json)
		print_json(&rep);
	else
		print_text(&rep);
	for (int i = 0; i < rep.w.n; i++)
		fprintf(stderr, "%s: warning: %s\n", cli_command(), rep.w.text[i]);

	rc = 0;
	if (rep.a.plot) {
		char title[256];
		snprintf(title, sizeof(title), "%s, %s", rep.vi.v.name, rep.m.name);
		for (char *c = title; *c; c++)
			if (*c == '"')
				*c = '\'';
		if (rep.n_sweep)
			rc = plot_figure1(rep.a.plot, rep.sweep, rep.n_sweep,
					  given(rep.a.fit_apogee) ? rep.a.fit_apogee : NAN, title, &err);
		else
			rc = plot_figure2(rep.a.plot, &rep.in, &rep.r,
					  rep.have_numeric ? &rep.nr : NULL, title, &err);
		if (rc) {
			fprintf(stderr, "%s: %s\n", cli_command(), err.msg);
			rc = ad_exit_status(rc);
		}
	}
	free(rep.sweep);
	free(rep.ff.fl);
	free(rep.ff.cds);
	free(rep.ff.motor_used);
	predict_numeric_result_free(&rep.nr);
	motor_curve_free(&rep.m.curve);
	if (st)
		store_close(st);
	return rc;
}

AD_COMMAND(predict, "closed-form flight prediction: apogee, delay, Cd fit, optimum mass");
