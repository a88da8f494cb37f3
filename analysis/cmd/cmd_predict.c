/*
 * cmd_predict.c - `aerodaq predict`: the closed-form flight prediction
 * of seed 000 (Gearhart 1992) for a motor and a vehicle, from the
 * database or given on the command line, with Cd fits, optimum mass, a
 * Cd sweep, Caporaso's approximation, a numerical comparison and the
 * dynamic stability along the flight. The numbers come from
 * analysis/predict_run.h; this file parses, finds the motor, vehicle and
 * flights, and prints.
 */
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

#include "analysis/cmd/cli.h"
#include "analysis/db/store.h"
#include "analysis/plot.h"
#include "analysis/predict.h"
#include "analysis/predict_run.h"
#include "common/format/motor.h"
#include "common/log.h"
#include "common/util.h"

int cmd_predict(int argc, char **argv);

#define MAX_DELAYS 16
#define MAX_WARNINGS 16

/* Everything parsed from the command line; NAN = not given. */
struct args {
	const char *motor, *eng, *rse, *delays, *vehicle, *plot, *db;
	double thrust, burn, mmass, pmass;
	double mass, diam, cd, k, inertia, k1, k2, nozzle, guide;
	double temp_f, temp_c, site_alt, rho, g;
	int stated, save_cd, optimize, caporaso, numeric, json;
	int c_thrust, c_mass, c_rho;
	int fit_cd;
	double fit_apogee;
	struct { double from, to, step; size_t n; } sweep;
};

/* "cd=FROM:TO:STEP", 0 < FROM <= TO, STEP > 0, at most PREDICT_RUN_MAX_SWEEP values */
static int parse_sweep(const char *s, void *target, char *expected, size_t size)
{
	struct args *a = target;
	char buf[128], *p1, *p2;
	double n;

	snprintf(expected, size, "cd=FROM:TO:STEP with 0 < FROM <= TO, STEP > 0 and at most %d "
		 "values (only Cd can be swept)", PREDICT_RUN_MAX_SWEEP);
	if (strncmp(s, "cd=", 3) != 0 || ad_strlcpy(buf, s + 3, sizeof(buf)) >= sizeof(buf))
		return -1;
	p1 = strchr(buf, ':');
	p2 = p1 ? strchr(p1 + 1, ':') : NULL;
	if (!p1 || !p2)
		return -1;
	*p1++ = '\0';
	*p2++ = '\0';
	if (ad_parse_double(buf, &a->sweep.from) || ad_parse_double(p1, &a->sweep.to) ||
	    ad_parse_double(p2, &a->sweep.step))
		return -1;
	if (!(a->sweep.from > 0) || !(a->sweep.to >= a->sweep.from) || !(a->sweep.step > 0))
		return -1;
	n = floor((a->sweep.to - a->sweep.from) / a->sweep.step + 1e-9) + 1;
	if (n > PREDICT_RUN_MAX_SWEEP)
		return -1;
	a->sweep.n = (size_t)n;
	return 0;
}

#define OFF(f) offsetof(struct args, f)
#define POSITIVE(u) .type = CLI_NUMBER, .unit = (u), .min = 0, .max = INFINITY, .flags = CLI_MIN_OPEN
#define NONNEGATIVE(u) .type = CLI_NUMBER, .unit = (u), .min = 0, .max = INFINITY

static const struct cli_opt predict_opts[] = {
	{ .type = CLI_SECTION, .help = "Motor (exactly one):" },
	{ .name = "motor", .type = CLI_STRING, .off = OFF(motor), .arg = "NAME", .group = 1,
	  .help = "from the database (its curve: window impulse / 5 % burn time; --stated: the "
		  "published values)" },
	{ .name = "eng", .type = CLI_STRING, .off = OFF(eng), .arg = "FILE", .group = 1,
	  .help = "a RASP file (same reduction)" },
	{ .name = "rse", .type = CLI_STRING, .off = OFF(rse), .arg = "FILE", .group = 1,
	  .help = "a RockSim file (same reduction)" },
	{ .name = "thrust-n", POSITIVE("N"), .off = OFF(thrust), .arg = "N", .group = 1,
	  .help = "explicit motor: average thrust", .alias = { { "thrust" } } },
	{ .name = "burn-time-s", .type = CLI_NUMBER, .unit = "s", .min = 0, .max = INFINITY, .off = OFF(burn), .arg = "S", .group = 1,
	  .flags = CLI_MIN_OPEN | CLI_JOIN, .help = "explicit motor: burn time",
	  .alias = { { "burn-time" } } },
	{ .name = "motor-mass-kg", .type = CLI_NUMBER, .unit = "kg", .min = 0, .max = INFINITY,
	  .off = OFF(mmass), .arg = "KG", .group = 1,
	  .flags = CLI_MIN_OPEN | CLI_JOIN, .help = "explicit motor: loaded motor mass",
	  .alias = { { "motor-mass" } } },
	{ .name = "prop-mass-kg", .type = CLI_NUMBER, .unit = "kg", .min = 0, .max = INFINITY,
	  .off = OFF(pmass), .arg = "KG", .group = 1,
	  .flags = CLI_JOIN, .help = "explicit motor: propellant mass", .alias = { { "prop-mass" } } },
	{ .name = "delays", .type = CLI_STRING, .off = OFF(delays), .arg = "LIST",
	  .help = "offered delays, s (\"6-10-14\"); overrides the motor's" },
	{ .name = "stated", .type = CLI_FLAG, .off = OFF(stated),
	  .help = "a database motor's stated average thrust and burn time, not its curve" },
	{ .type = CLI_SECTION, .help = "Vehicle (the options override a database vehicle):" },
	{ .name = "vehicle", .type = CLI_STRING, .off = OFF(vehicle), .arg = "NAME",
	  .help = "from the database" },
	{ .name = "mass-kg", NONNEGATIVE("kg"), .off = OFF(mass), .arg = "KG",
	  .help = "empty mass (without motor)", .alias = { { "mass" } } },
	{ .name = "diameter-mm", POSITIVE("mm"), .off = OFF(diam), .arg = "MM", .scale = 1e-3,
	  .help = "maximum body diameter", .alias = { { "diameter", "m", 1e3 } } },
	{ .name = "cd", POSITIVE(""), .off = OFF(cd), .arg = "X", .help = "drag coefficient" },
	{ .name = "k-kg-per-m", POSITIVE("kg/m"), .off = OFF(k), .arg = "KG/M",
	  .help = "fixed drag constant instead of (pi/8) rho Cd d^2", .alias = { { "k" } } },
	{ .name = "inertia-kgm2", POSITIVE("kg m^2"), .off = OFF(inertia), .arg = "KGM2",
	  .help = "dynamic stability: I_L about the CG", .alias = { { "inertia" } } },
	{ .name = "k1-m3", .type = CLI_NUMBER, .unit = "m^3", .min = -1e9, .max = 1e9,
	  .off = OFF(k1), .arg = "M3", .help = "dynamic stability: K1 = C1 / (rho V^2 / 2)",
	  .alias = { { "k1" } } },
	{ .name = "k2-m4", .type = CLI_NUMBER, .unit = "m^4", .min = -1e9, .max = 1e9,
	  .off = OFF(k2), .arg = "M4", .help = "dynamic stability: K2 = C2 / (rho V / 2)",
	  .alias = { { "k2" } } },
	{ .name = "nozzle-cg-m", NONNEGATIVE("m"), .off = OFF(nozzle), .arg = "M",
	  .help = "nozzle exit aft of the CG (jet damping)", .alias = { { "nozzle-cg" } } },
	{ .name = "guide-length-m", POSITIVE("m"), .off = OFF(guide), .arg = "M",
	  .help = "launch guide (the stability at guide exit)", .alias = { { "guide-length" } } },
	{ .type = CLI_SECTION, .help = "Site (default: standard day, 59 F at sea level, rho 1.225):" },
	{ .name = "temp-f", .type = CLI_NUMBER, .unit = "F", .min = -100, .max = 200,
	  .off = OFF(temp_f), .arg = "F", .group = 2, .help = "air temperature (density by eq 19, Mach)" },
	{ .name = "temp-c", .type = CLI_NUMBER, .unit = "C", .min = -73, .max = 93,
	  .off = OFF(temp_c), .arg = "C", .group = 2, .help = "the same in degrees Celsius" },
	{ .name = "site-alt-m", .type = CLI_NUMBER, .unit = "m", .min = -500, .max = 10000,
	  .off = OFF(site_alt), .arg = "M", .group = 3, .help = "site altitude (density by eq 19)" },
	{ .name = "rho-kg-m3", POSITIVE("kg/m^3"), .off = OFF(rho), .arg = "KG/M3", .group = 3,
	  .help = "density directly (temperature then only for Mach)", .alias = { { "rho" } } },
	{ .name = "g-mps2", POSITIVE("m/s^2"), .off = OFF(g), .arg = "M/S2", .def = "9.80665",
	  .help = "gravity", .alias = { { "g" } } },
	{ .type = CLI_SECTION, .help = "Analyses:" },
	{ .name = "fit-cd", .type = CLI_NUMBER, .unit = "m", .min = 0, .max = INFINITY,
	  .off = OFF(fit_apogee), .arg = "APOGEE_M",
	  .flags = CLI_MIN_OPEN | CLI_OPTIONAL,
	  .help = "Cd from one tracked apogee (--fit-cd APOGEE_M), or without a value by least "
		  "squares over the vehicle's stored flights" },
	{ .name = "save-cd", .type = CLI_FLAG, .off = OFF(save_cd),
	  .help = "store that fitted Cd on the vehicle" },
	{ .name = "optimize-mass", .type = CLI_FLAG, .off = OFF(optimize),
	  .help = "empty mass of the highest apogee (k fixed)" },
	{ .name = "sweep", .type = CLI_CUSTOM, .parse = parse_sweep, .off = 0, .arg = "cd=A:B:STEP",
	  .help = "apogee vs Cd table (with --plot: Figure 1)" },
	{ .name = "plot", .type = CLI_CUSTOM, .parse = cli_parse_plot, .off = OFF(plot), .arg = "OUT",
	  .help = "altitude and velocity vs time (Figure 2); .png .svg .pdf .txt" },
	{ .name = "caporaso", .type = CLI_FLAG, .off = OFF(caporaso),
	  .help = "Caporaso's approximation (seed 001) beside it" },
	{ .name = "numeric", .type = CLI_FLAG, .off = OFF(numeric),
	  .help = "numerical integration with the thrust curve, mass falling with burned impulse, "
		  "rho(h); difference in %" },
	{ .name = "const-thrust", .type = CLI_FLAG, .off = OFF(c_thrust),
	  .help = "--numeric with the closed form's constant thrust" },
	{ .name = "const-mass", .type = CLI_FLAG, .off = OFF(c_mass),
	  .help = "--numeric with the closed form's constant masses" },
	{ .name = "const-rho", .type = CLI_FLAG, .off = OFF(c_rho),
	  .help = "--numeric with a constant density" },
	{ .type = CLI_SECTION, .help = "Output:" },
	{ .name = "json", .type = CLI_FLAG, .off = OFF(json), .help = "one JSON object on stdout" },
	{ .name = "db", .type = CLI_STRING, .off = OFF(db), .arg = "PATH",
	  .help = "database (default $AERODAQ_DB or ~/.local/share/aerodaq/aerodaq.db)" },
};

static const struct cli_group predict_groups[] = {
	{ 1, "motor", 1, NULL },
};

static const struct cli_spec spec_predict = {
	.name = "predict",
	.usage = "predict MOTOR VEHICLE [SITE] [OPTIONS]",
	.about = "Closed-form flight prediction (Gearhart 1992, seed 000 eqs 1-19): the\n"
		 "article's table, Mach at burnout, optimum and nearest offered delay.\n",
	.epilog = "A plot that cannot be made (no gnuplot) is a warning: the numbers are\n"
		  "printed, the script and data are kept, and the exit status is 1.\n"
		  "Exit status: 0 ok; 2 bad or missing input, conflicting options, a rocket\n"
		  "that does not lift off (F <= m g), an unreachable tracked apogee; 1 other\n"
		  "failures (database, plot).\n",
	.max_args = 0,
	.opts = CLI_TABLE(predict_opts),
	.groups = CLI_TABLE(predict_groups),
};

static int given(double v)
{
	return !isnan(v);
}

/* Conflicts and missing inputs that need no file or database; 0 or 2. */
static int check_args(const struct args *a)
{
	int explicit_any = given(a->thrust) || given(a->burn);
	int explicit_all = given(a->thrust) && given(a->burn) && given(a->mmass) && given(a->pmass);
	int sources = !!a->motor + !!a->eng + !!a->rse + !!explicit_any;

	if (sources == 0 && !given(a->mmass) && !given(a->pmass))
		return cli_usage("no motor: give --motor NAME, --eng FILE, --rse FILE or "
				 "--thrust-n N --burn-time-s S --motor-mass-kg KG --prop-mass-kg KG");
	if (sources == 0 || (explicit_any && !explicit_all))
		return cli_usage("explicit motor incomplete: --thrust-n, --burn-time-s, "
				 "--motor-mass-kg and --prop-mass-kg are all needed");
	if (a->stated && !a->motor)
		return cli_usage("--stated applies to a database motor (--motor NAME)");
	if (!a->vehicle && !given(a->mass))
		return cli_usage("missing --mass-kg KG (empty mass without motor) or --vehicle NAME");
	if (given(a->k) && (a->fit_cd || a->sweep.n))
		return cli_usage("--k-kg-per-m fixes the drag constant: it cannot be combined with "
				 "--fit-cd or --sweep, which vary Cd");
	if (a->save_cd && !(a->fit_cd && a->vehicle))
		return cli_usage("--save-cd needs --fit-cd with --vehicle NAME");
	if ((a->c_thrust || a->c_mass || a->c_rho) && !a->numeric)
		return cli_usage("--const-thrust/--const-mass/--const-rho modify --numeric");
	if (a->fit_cd && !given(a->fit_apogee) && !a->vehicle)
		return cli_usage("--fit-cd without an apogee needs --vehicle NAME with stored flights");
	return 0;
}

/* ---- the motor, whatever its source --------------------------------------- */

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

/* Reduces a curve to the closed form's F and t_b (5 % window, as `aerodaq thrust`). */
static int motor_from_curve(struct motor_in *m, const char *what, struct ad_error *err)
{
	double win;
	int rc = predict_curve_average(m->curve.t_s, m->curve.f_n, m->curve.n, &m->thrust_n,
				       &m->burn_time_s, &win, &m->total_impulse_ns, err);

	if (rc) {
		ad_error_prefix(err, "%s", what);
		return rc;
	}
	m->motor_mass_kg = m->curve.total_mass_kg;
	m->prop_mass_kg = m->curve.prop_mass_kg;
	snprintf(m->source, sizeof(m->source),
		 "curve: window impulse %.1f N s / 5 %% burn time", win);
	ad_strlcpy(m->delay_text, m->curve.delays, sizeof(m->delay_text));
	return 0;
}

/* A database motor: its first curve unless --stated or it has none. 0 or the exit status. */
static int motor_from_store(struct store *st, const struct store_motor *sm, int stated,
			    struct motor_in *m)
{
	struct ad_error err = CLI_ERROR;

	snprintf(m->name, sizeof(m->name), "%s %s", sm->manufacturer, sm->designation);
	if (!stated && sm->n_curves > 0) {
		if (store_load_curve(st, sm->id, 0, &m->curve, &err) || motor_from_curve(m, m->name, &err))
			return cli_fail_err(&err);
		/* the motor record's masses and delays are the published ones */
		if (sm->total_mass_kg > 0)
			m->motor_mass_kg = sm->total_mass_kg;
		if (sm->prop_mass_kg > 0)
			m->prop_mass_kg = sm->prop_mass_kg;
	} else {
		if (!(sm->average_thrust_n > 0) || !(sm->burn_time_s > 0))
			return cli_fail(2, "motor '%s' has no stated average thrust and burn time%s",
					m->name, sm->n_curves > 0 ? " (drop --stated to use its curve)"
								  : " and no thrust curve");
		m->thrust_n = sm->average_thrust_n;
		m->burn_time_s = sm->burn_time_s;
		m->motor_mass_kg = sm->total_mass_kg;
		m->prop_mass_kg = sm->prop_mass_kg;
		snprintf(m->source, sizeof(m->source), "stated average thrust and burn time");
	}
	if (!(m->motor_mass_kg > 0) || !(m->prop_mass_kg >= 0))
		return cli_fail(2, "motor '%s' has no total or propellant mass in the database", m->name);
	ad_strlcpy(m->delay_text, sm->delays, sizeof(m->delay_text));
	return 0;
}

/* The motor of --motor, --eng, --rse or the explicit options; 0 or the exit status. */
static int load_motor(const struct args *a, struct store **st, struct motor_in *m)
{
	struct ad_error err = CLI_ERROR;
	int rc = 0;

	memset(m, 0, sizeof(*m));
	motor_curve_init(&m->curve);
	if (a->motor) {
		struct store_motor sm;
		if (!*st && (rc = cli_store_open(a->db, st)))
			return rc;
		if (store_find_motor(*st, a->motor, &sm, &err))
			return cli_fail_err(&err);
		if ((rc = motor_from_store(*st, &sm, a->stated, m)))
			return rc;
	} else if (a->eng || a->rse) {
		const char *path = a->eng ? a->eng : a->rse;
		rc = a->eng ? motor_read_eng(path, 0, &m->curve, NULL, &err)
			    : motor_read_rse(path, 0, &m->curve, NULL, &err);
		if (rc)
			return cli_fail_err(&err);
		snprintf(m->name, sizeof(m->name), "%s%s%s", m->curve.manufacturer,
			 m->curve.manufacturer[0] ? " " : "", m->curve.name);
		if (motor_from_curve(m, path, &err))
			return cli_fail_err(&err);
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
		return cli_fail(2, "%s: delays '%s': expected a list like 6-10-14 (seconds) or P",
				a->delays ? "--delays" : m->name, m->delay_text);
	return 0;
}

/* ---- the vehicle and the site ---------------------------------------------- */

/* The vehicle: database record (NAN = unknown) with the options over it. */
struct vehicle_in {
	struct store_vehicle v;
	int from_db;
};

static double pick(double opt, double db)
{
	return given(opt) ? opt : db;
}

static int load_vehicle(const struct args *a, struct store **st, struct vehicle_in *vi)
{
	struct ad_error err = CLI_ERROR;
	int rc;

	memset(vi, 0, sizeof(*vi));
	if (a->vehicle) {
		if (!*st && (rc = cli_store_open(a->db, st)))
			return rc;
		if (store_find_vehicle(*st, a->vehicle, &vi->v, &err))
			return cli_fail_err(&err);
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
		return cli_fail(2, "vehicle '%s' has no empty mass: give --mass-kg KG", vi->v.name);
	if (!given(a->k) && !given(vi->v.diameter_m))
		return cli_fail(2, "missing body diameter: give --diameter-mm MM (or --k-kg-per-m)");
	if (!given(a->k) && !a->fit_cd && !given(vi->v.cd))
		return cli_fail(2, "missing drag coefficient: give --cd X (or --fit-cd)");
	return 0;
}

struct site {
	double rho, temp_f, g;
	int temp_given;
	char text[160];
};

static void site_of(const struct args *a, struct site *s)
{
	s->temp_given = given(a->temp_f);
	s->temp_f = s->temp_given ? a->temp_f : PREDICT_STANDARD_TEMP_F;
	s->g = a->g;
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

/* ---- the vehicle's stored flights, for --fit-cd without an apogee ---------- */

struct warnings {
	char text[MAX_WARNINGS][256];
	int n;
};

static void warn_add(struct warnings *w, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void warn_add(struct warnings *w, const char *fmt, ...)
{
	va_list ap;

	if (w->n >= MAX_WARNINGS)
		return;
	va_start(ap, fmt);
	vsnprintf(w->text[w->n++], sizeof(w->text[0]), fmt, ap);
	va_end(ap);
}

struct flights {
	size_t n;
	struct store_flight *fl;
	struct predict_flight *pf;
	char (*motor_used)[160];	/* per flight: the motor its fit used */
};

static void flights_free(struct flights *ff)
{
	free(ff->fl);
	free(ff->pf);
	free(ff->motor_used);
}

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

/* Flight i's motor: linked, found by name, else the command's (said so). */
static int flight_motor(const struct args *a, struct store *st, const struct store_flight *f,
			size_t i, const struct motor_in *cmd_motor, struct motor_in *m,
			struct warnings *w)
{
	struct store_motor sm;
	struct ad_error err = CLI_ERROR;

	memset(m, 0, sizeof(*m));
	motor_curve_init(&m->curve);
	if (f->motor_id > 0) {
		if (store_get_motor(st, f->motor_id, &sm, &err))
			return cli_fail_err(&err);
		return motor_from_store(st, &sm, a->stated, m);
	}
	if (find_flight_motor(st, f->motor_name, &sm) == 0)
		return motor_from_store(st, &sm, a->stated, m);
	/* not in the database: the command's motor, said so */
	*m = *cmd_motor;
	motor_curve_init(&m->curve);	/* the curve is not owned here */
	warn_add(w, "flight %zu (%s): motor '%s' is not in the database; fitted with the "
		 "command's motor %s", i + 1, f->date, f->motor_name, cmd_motor->name);
	return 0;
}

static void run_motor_of(const struct motor_in *m, struct predict_run_motor *out)
{
	out->thrust_n = m->thrust_n;
	out->burn_time_s = m->burn_time_s;
	out->motor_mass_kg = m->motor_mass_kg;
	out->prop_mass_kg = m->prop_mass_kg;
	out->delays_s = m->delays;
	out->n_delays = m->n_delays > 0 ? (size_t)m->n_delays : 0;
	out->curve = m->curve.n > 0 ? &m->curve : NULL;
	out->total_impulse_ns = m->total_impulse_ns;
}

static void run_vehicle_of(const struct args *a, const struct store_vehicle *v,
			   struct predict_run_vehicle *out)
{
	out->empty_mass_kg = v->empty_mass_kg;
	out->diameter_m = v->diameter_m;
	out->cd = v->cd;
	out->k_kg_per_m = a->k;
	out->inertia_kgm2 = v->inertia_kgm2;
	out->k1_m3 = v->k1_m3;
	out->k2_m4 = v->k2_m4;
	out->nozzle_cg_m = v->nozzle_cg_m;
	out->guide_length_m = v->guide_length_m;
}

/* The vehicle's stored flights as the fit's input; 0 or the exit status. */
static int load_flights(const struct args *a, struct store *st, const struct vehicle_in *vi,
			const struct motor_in *cmd_motor, const struct site *site,
			struct flights *ff, struct warnings *w)
{
	struct ad_error err = CLI_ERROR;
	struct predict_run_vehicle rv;
	int rc;

	if (store_list_flights(st, vi->v.id, &ff->fl, &ff->n, &err))
		return cli_fail_err(&err);
	if (ff->n == 0)
		return cli_fail(2, "vehicle '%s' has no stored flights: give --fit-cd APOGEE_M",
				vi->v.name);
	ff->pf = calloc(ff->n, sizeof(*ff->pf));
	ff->motor_used = calloc(ff->n, sizeof(*ff->motor_used));
	if (!ff->pf || !ff->motor_used)
		return cli_fail(1, "out of memory");
	run_vehicle_of(a, &vi->v, &rv);
	for (size_t i = 0; i < ff->n; i++) {
		const struct store_flight *f = &ff->fl[i];
		struct predict_run_flight rf = { f->liftoff_mass_kg, f->diameter_m,
						 f->site_temperature_c, f->site_altitude_m,
						 f->apogee_m, f->apogee_error_pct };
		struct predict_run_motor rm;
		struct motor_in m;
		if ((rc = flight_motor(a, st, f, i, cmd_motor, &m, w))) {
			motor_curve_free(&m.curve);
			return rc;
		}
		ad_strlcpy(ff->motor_used[i], m.name, sizeof(ff->motor_used[i]));
		run_motor_of(&m, &rm);
		predict_run_flight_input(&rm, &rv, &rf, site->temp_f, a->site_alt, a->rho, site->g,
					 &ff->pf[i]);
		motor_curve_free(&m.curve);
	}
	return 0;
}

/* Everything one run found and computed, for the printers. */
struct report {
	struct args a;
	struct motor_in m;
	struct vehicle_in vi;
	struct site site;
	struct flights ff;
	struct warnings w;	/* the command's own (flights), before the run's */
	struct predict_run_report run;
};

/* ---- output ---------------------------------------------------------------- */

/* --fit-cd over flights: the fit and each flight's own Cd. */
static void json_cd_fit(cJSON *o, const struct report *rp)
{
	cJSON *x = cJSON_AddObjectToObject(o, "cd_fit"), *arr;

	cli_json_num(x, "flights", (double)rp->ff.n);
	cli_json_num(x, "cd_stderr", rp->run.fit.cd_stderr);
	cli_json_num(x, "cd_min", rp->run.fit.cd_min);
	cli_json_num(x, "cd_max", rp->run.fit.cd_max);
	cli_json_num(x, "cd_mean", rp->run.fit.cd_mean);
	cli_json_num(x, "cd_stddev", rp->run.fit.cd_stddev);
	cli_json_num(x, "rms_residual_m", rp->run.fit.rms_residual_m);
	arr = cJSON_AddArrayToObject(x, "per_flight");
	for (size_t i = 0; i < rp->ff.n; i++) {
		cJSON *f = cJSON_CreateObject();
		cJSON_AddStringToObject(f, "date", rp->ff.fl[i].date);
		cJSON_AddStringToObject(f, "motor", rp->ff.fl[i].motor_name);
		cJSON_AddStringToObject(f, "motor_used", rp->ff.motor_used[i]);
		cli_json_num(f, "apogee_m", rp->ff.fl[i].apogee_m);
		cli_json_num(f, "cd", rp->run.flight_cd[i]);
		cJSON_AddItemToArray(arr, f);
	}
}

/* The closed form's table, the site and the nearest delay. */
static void json_closed_form(cJSON *o, const struct report *rp)
{
	const struct predict_run_report *r = &rp->run;
	cJSON *x;

	cJSON_AddStringToObject(o, "motor", rp->m.name);
	cJSON_AddStringToObject(o, "motor_source", rp->m.source);
	cJSON_AddStringToObject(o, "vehicle", rp->vi.v.name);
	cli_json_num(o, "thrust_n", r->in.thrust_n);
	cli_json_num(o, "burn_time_s", r->in.burn_time_s);
	cli_json_num(o, "motor_mass_kg", r->in.motor_mass_kg);
	cli_json_num(o, "prop_mass_kg", r->in.prop_mass_kg);
	cli_json_num(o, "empty_mass_kg", r->in.empty_mass_kg);
	cli_json_num(o, "diameter_m", r->in.k_kg_per_m > 0 ? NAN : r->in.diameter_m);
	if (!rp->a.fit_cd)
		cli_json_num(o, "cd", r->in.k_kg_per_m > 0 ? NAN : r->in.cd);
	cli_json_num(o, "g_mps2", r->in.g_mps2);
	cli_json_num(o, "temperature_f", rp->site.temp_f);
	cli_json_num(o, "avg_boost_mass_kg", r->r.avg_boost_mass_kg);
	cli_json_num(o, "burnout_mass_kg", r->r.burnout_mass_kg);
	cli_json_num(o, "k_kg_per_m", r->r.k_kg_per_m);
	cli_json_num(o, "rho_kg_m3", r->in.rho_kg_m3);
	cli_json_num(o, "burnout_velocity_mps", r->r.burnout_velocity_mps);
	cli_json_num(o, "burnout_altitude_m", r->r.burnout_altitude_m);
	cli_json_num(o, "coast_time_s", r->r.coast_time_s);
	cli_json_num(o, "coast_height_m", r->r.coast_height_m);
	cli_json_num(o, "apogee_m", r->r.apogee_m);
	cli_json_num(o, "apogee_ft", r->r.apogee_m / AD_FT_M);
	cli_json_num(o, "time_to_apogee_s", r->r.time_to_apogee_s);
	cli_json_num(o, "speed_of_sound_mps", r->sound_mps);
	cli_json_num(o, "burnout_mach", r->mach);
	cli_json_num(o, "thrust_to_weight", r->r.thrust_to_weight);
	cli_json_num(o, "optimum_delay_s", r->r.coast_time_s);
	if (rp->m.n_delays > 0) {
		x = cJSON_AddObjectToObject(o, "nearest_delay");
		cli_json_num(x, "delay_s", r->delay_s);
		cli_json_num(x, "deploy_time_s", r->in.burn_time_s + r->delay_s);
		cli_json_num(x, "deploy_altitude_m", r->deploy_alt_m);
		cli_json_num(x, "deploy_velocity_mps", r->deploy_vel_mps);
	} else {
		cJSON_AddNullToObject(o, "nearest_delay");
	}
}

/* --optimize-mass, --sweep, --caporaso. */
static void json_analyses(cJSON *o, const struct report *rp)
{
	const struct predict_run_report *r = &rp->run;
	cJSON *x, *arr;

	if (rp->a.optimize) {
		cli_json_num(o, "optimum_empty_mass_kg", r->opt_mass_kg);
		cli_json_num(o, "optimum_apogee_m", r->opt_apogee_m);
		cJSON_AddBoolToObject(o, "optimum_at_zero_mass", r->opt_bound);
	}
	if (r->n_sweep) {
		arr = cJSON_AddArrayToObject(o, "sweep");
		for (size_t i = 0; i < r->n_sweep; i++) {
			cJSON *p = cJSON_CreateObject();
			cli_json_num(p, "cd", r->sweep[2 * i]);
			cli_json_num(p, "apogee_m", r->sweep[2 * i + 1]);
			cJSON_AddItemToArray(arr, p);
		}
	}
	if (rp->a.caporaso) {
		x = cJSON_AddObjectToObject(o, "caporaso");
		cli_json_num(x, "burnout_velocity_mps", r->cap.burnout_velocity);
		cli_json_num(x, "burnout_altitude_m", r->cap.burnout_altitude);
		cli_json_num(x, "coast_height_m", r->cap.coast_height);
		cli_json_num(x, "coast_time_s", r->cap.coast_time_s);
		cli_json_num(x, "apogee_m", r->cap.apogee);
	}
}

/* --numeric and the stability along the flight. */
static void json_numeric_stability(cJSON *o, const struct report *rp)
{
	const struct predict_run_report *r = &rp->run;
	cJSON *x, *arr;

	if (r->have_numeric) {
		x = cJSON_AddObjectToObject(o, "numeric");
		cJSON_AddStringToObject(x, "thrust",
					(rp->a.c_thrust || rp->m.curve.n == 0) ? "constant" : "curve");
		cJSON_AddStringToObject(x, "mass", rp->a.c_mass ? "constant" : "falling with impulse");
		cJSON_AddStringToObject(x, "density", rp->a.c_rho ? "constant" : "exp(-h/10243)");
		cli_json_num(x, "apogee_m", r->nr.apogee_m);
		cli_json_num(x, "max_velocity_mps", r->nr.max_velocity_mps);
		cli_json_num(x, "max_velocity_time_s", r->nr.max_velocity_time_s);
		cli_json_num(x, "burnout_velocity_mps", r->nr.burnout_velocity_mps);
		cli_json_num(x, "burnout_altitude_m", r->nr.burnout_altitude_m);
		cli_json_num(x, "burnout_time_s", r->nr.burnout_time_s);
		cli_json_num(x, "time_to_apogee_s", r->nr.time_to_apogee_s);
		cli_json_num(x, "liftoff_time_s", r->nr.liftoff_time_s);
		cli_json_num(x, "closed_form_difference_pct", r->numeric_rows[0].pct);
	}
	if (!r->n_stab)
		return;
	arr = cJSON_AddArrayToObject(o, "stability");
	for (int i = 0; i < r->n_stab; i++) {
		const struct predict_run_stab *s = &r->stab[i];
		cJSON *p = cJSON_CreateObject();
		cJSON_AddStringToObject(p, "point", s->where);
		cli_json_num(p, "time_s", s->time_s);
		cli_json_num(p, "altitude_m", s->altitude_m);
		cli_json_num(p, "speed_mps", s->p.speed_mps);
		cli_json_num(p, "rho_kg_m3", s->p.rho_kg_m3);
		cli_json_num(p, "c1_nm_per_rad", s->p.c1_nm_per_rad);
		cli_json_num(p, "c2_nms_per_rad", s->p.c2_nms_per_rad);
		cli_json_num(p, "c2_jet_nms_per_rad", s->p.c2_jet_nms_per_rad);
		cli_json_num(p, "natural_frequency_rad_s", s->p.natural_freq_rad_s);
		cli_json_num(p, "natural_frequency_hz", s->p.natural_freq_hz);
		cli_json_num(p, "damping_ratio", s->p.damping_ratio);
		cJSON_AddStringToObject(p, "band", predict_band_name(s->p.band));
		cJSON_AddItemToArray(arr, p);
	}
}

/* --json: one object, keys as docs/predict.md lists them. */
static int print_json(const struct report *rp)
{
	cJSON *o = cJSON_CreateObject(), *arr;

	json_closed_form(o, rp);
	if (rp->a.fit_cd) {
		cli_json_num(o, "cd", rp->run.fitted_cd);
		if (!given(rp->a.fit_apogee))
			json_cd_fit(o, rp);
	}
	json_analyses(o, rp);
	json_numeric_stability(o, rp);
	arr = cJSON_AddArrayToObject(o, "warnings");
	for (int i = 0; i < rp->w.n; i++)
		cJSON_AddItemToArray(arr, cJSON_CreateString(rp->w.text[i]));
	for (int i = 0; i < rp->run.n_warnings; i++)
		cJSON_AddItemToArray(arr, cJSON_CreateString(rp->run.warnings[i]));
	return cli_json_print(o, 0);
}

/* A row "label  a  b  pct" of a comparison. */
static void print_rows(const struct predict_run_row *rows, size_t n)
{
	for (size_t i = 0; i < n; i++)
		printf("  %-24s %12.2f %12.2f %+9.1f %%\n", rows[i].label, rows[i].a, rows[i].b,
		       rows[i].pct);
}

/* What was flown: motor, vehicle, site, and the Cd fit. */
static void print_inputs(const struct report *rp)
{
	const struct predict_input *in = &rp->run.in;
	const struct predict_cd_fit *fit = &rp->run.fit;

	printf("%s on %s (closed form: Gearhart 1992, seed 000 eqs 1-19)\n", rp->vi.v.name, rp->m.name);
	printf("  motor: F %.4g N, t_b %.4g s (%s), motor %.4g kg, propellant %.4g kg\n",
	       in->thrust_n, in->burn_time_s, rp->m.source, in->motor_mass_kg, in->prop_mass_kg);
	if (in->k_kg_per_m > 0)
		printf("  vehicle: empty %.4g kg, k %.6g kg/m (given)\n", in->empty_mass_kg,
		       in->k_kg_per_m);
	else
		printf("  vehicle: empty %.4g kg, d %.4g m, Cd %.5g%s\n", in->empty_mass_kg,
		       in->diameter_m, in->cd, rp->a.fit_cd ? " (fitted)" : "");
	printf("  site: %s, g %.6g m/s^2, speed of sound %.1f m/s (%.1f F%s)\n", rp->site.text,
	       in->g_mps2, rp->run.sound_mps, rp->site.temp_f, rp->site.temp_given ? "" : ", standard day");
	if (!rp->a.fit_cd)
		return;
	if (given(rp->a.fit_apogee)) {
		printf("\n  Cd fitted to the tracked apogee %.1f m: %.5f\n", rp->a.fit_apogee,
		       rp->run.fitted_cd);
	} else {
		printf("\n  Cd by least squares over %zu flight%s: %.5f", rp->ff.n,
		       rp->ff.n == 1 ? "" : "s", fit->cd);
		if (rp->ff.n >= 2)
			printf(" +- %.5f (single flights %.5f .. %.5f, sd %.5f)", fit->cd_stderr,
			       fit->cd_min, fit->cd_max, fit->cd_stddev);
		else if (fit->cd_stderr > 0)
			printf(" +- %.5f (from the tracking error)", fit->cd_stderr);
		printf(", rms residual %.1f m\n", fit->rms_residual_m);
		for (size_t i = 0; i < rp->ff.n; i++)
			printf("    %-12s %-16s apogee %8.1f m  Cd %.5f  (motor %s)\n", rp->ff.fl[i].date,
			       rp->ff.fl[i].motor_name, rp->ff.fl[i].apogee_m, rp->run.flight_cd[i],
			       rp->ff.motor_used[i]);
	}
	if (rp->a.save_cd)
		printf("  stored on vehicle '%s'\n", rp->vi.v.name);
}

/* The article's table. */
static void print_table(const struct report *rp)
{
	const struct predict_run_report *r = &rp->run;

	printf("\n");
	printf("  %-26s %12.4f kg\n", "average boost mass", r->r.avg_boost_mass_kg);
	printf("  %-26s %12.4f kg\n", "burnout mass", r->r.burnout_mass_kg);
	printf("  %-26s %12.6g kg/m\n", "k", r->r.k_kg_per_m);
	printf("  %-26s %12.1f m/s\n", "burnout velocity", r->r.burnout_velocity_mps);
	printf("  %-26s %12.1f m\n", "burnout altitude", r->r.burnout_altitude_m);
	printf("  %-26s %12.2f s\n", "coast time", r->r.coast_time_s);
	printf("  %-26s %12.1f m  (%.0f ft)\n", "apogee", r->r.apogee_m, r->r.apogee_m / AD_FT_M);
	printf("  %-26s %12.2f s\n", "time to apogee", r->r.time_to_apogee_s);
	printf("  %-26s %12.3f\n", "Mach at burnout", r->mach);
	printf("  %-26s %12.2f\n", "thrust-to-weight", r->r.thrust_to_weight);
	printf("  %-26s %12.1f s\n", "optimum delay", r->r.coast_time_s);
	if (rp->m.n_delays > 0)
		printf("  %-26s %12.0f s: at %.1f s, %.1f m, %.1f m/s %s\n", "nearest offered delay",
		       r->delay_s, r->in.burn_time_s + r->delay_s, r->deploy_alt_m,
		       fabs(r->deploy_vel_mps), r->deploy_vel_mps >= 0 ? "rising" : "falling");
	else
		printf("  %-26s %12s\n", "nearest offered delay",
		       rp->m.delay_text[0] ? "none (plugged)" : "none known (--delays LIST)");
}

/* The requested blocks after the table. */
static void print_analyses(const struct report *rp)
{
	const struct predict_run_report *r = &rp->run;

	if (rp->a.optimize)
		printf("\n  optimum empty mass %.4f kg%s: apogee %.1f m (k fixed)\n", r->opt_mass_kg,
		       r->opt_bound ? " (the lightest airframe: the bound)" : "", r->opt_apogee_m);
	if (r->n_sweep) {
		printf("\n  %8s %12s %12s\n", "Cd", "apogee (m)", "apogee (ft)");
		for (size_t i = 0; i < r->n_sweep; i++)
			printf("  %8.4f %12.1f %12.0f\n", r->sweep[2 * i], r->sweep[2 * i + 1],
			       r->sweep[2 * i + 1] / AD_FT_M);
	}
	if (rp->a.caporaso) {
		printf("\n  Caporaso (seed 001; approximate, see docs/predict.md)\n");
		printf("  %-24s %12s %12s %10s\n", "", "Caporaso", "Gearhart", "Cap/Gea");
		print_rows(r->caporaso_rows, AD_ARRAY_SIZE(r->caporaso_rows));
	}
	if (r->have_numeric) {
		printf("\n  numeric (GSL rk8pd): thrust %s, mass %s, density %s\n",
		       rp->a.c_thrust	    ? "constant"
		       : rp->m.curve.n == 0 ? "constant (no curve)"
					    : "from the curve",
		       rp->a.c_mass ? "constant (closed form's)" : "falling with burned impulse",
		       rp->a.c_rho ? "constant" : "exp(-h/10243)");
		printf("  %-24s %12s %12s %10s\n", "", "closed form", "numeric", "cf/num");
		print_rows(r->numeric_rows, AD_ARRAY_SIZE(r->numeric_rows));
	}
	if (!r->n_stab)
		return;
	printf("\n  dynamic stability (Mandell; OpenRocket's damping bands)\n");
	printf("  %-11s %7s %8s %8s %10s %10s %8s %7s  %s\n", "point", "t (s)", "V (m/s)", "rho",
	       "C1 (N m)", "C2 (N m s)", "f_n (Hz)", "zeta", "band");
	for (int i = 0; i < r->n_stab; i++)
		printf("  %-11s %7.2f %8.1f %8.4f %10.4g %10.4g %8.2f %7.4f  %s\n", r->stab[i].where,
		       r->stab[i].time_s, r->stab[i].p.speed_mps, r->stab[i].p.rho_kg_m3,
		       r->stab[i].p.c1_nm_per_rad, r->stab[i].p.c2_nms_per_rad,
		       r->stab[i].p.natural_freq_hz, r->stab[i].p.damping_ratio,
		       predict_band_name(r->stab[i].p.band));
	if (!r->have_numeric)
		printf("  (the closed form peaks at burnout; --numeric gives the curve's peak speed)\n");
}

/* ---- plots ------------------------------------------------------------------ */

/* Figure 2: altitude and velocity against time, the integrator's beside. */
static int plot_figure2(const char *out, const struct predict_run_report *r, const char *title,
			struct ad_error *err)
{
	enum { N = 400 };
	const struct predict_numeric_result *nr = r->have_numeric ? &r->nr : NULL;
	struct plot *p = NULL;
	double *rows = malloc(N * 3 * sizeof(double)), *nrows = NULL;
	const char *dat, *ndat = NULL;
	char t[600];
	int rc;

	if (!rows)
		return ad_error_set(err, AD_ERR_NOMEM, "out of memory");
	for (int i = 0; i < N; i++) {
		double ts = r->r.time_to_apogee_s * i / (N - 1);
		rows[3 * i] = ts;
		predict_state_at(&r->in, &r->r, ts, &rows[3 * i + 1], &rows[3 * i + 2]);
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
		rc = plot_cmd(p, "set title %s noenhanced\n"
			      "set xlabel \"time from launch (s)\"\n"
			      "set ylabel \"altitude (m)\"\nset y2label \"velocity (m/s)\"\n"
			      "set ytics nomirror\nset y2tics\nset grid\nset key bottom center\n"
			      "set arrow from %g, graph 0 to %g, graph 1 nohead dashtype 2\n",
			      plot_quote(t, sizeof(t), title), r->in.burn_time_s, r->in.burn_time_s);
	if (!rc && ndat)
		rc = plot_cmd(p, "plot \"%s\" using 1:2 with lines lw 2 lc 1 title \"altitude, closed form\", "
			      "\"%s\" using 1:3 axes x1y2 with lines lw 2 lc 2 title \"velocity, closed form\", "
			      "\"%s\" using 1:2 with lines lw 2 lc 1 dashtype 2 title \"altitude, numeric\", "
			      "\"%s\" using 1:3 axes x1y2 with lines lw 2 lc 2 dashtype 2 title \"velocity, numeric\"\n",
			      dat, dat, ndat, ndat);
	else if (!rc)
		rc = plot_cmd(p, "plot \"%s\" using 1:2 with lines lw 2 lc 1 title \"altitude\", "
			      "\"%s\" using 1:3 axes x1y2 with lines lw 2 lc 2 title \"velocity\"\n",
			      dat, dat);
	if (!rc)
		rc = plot_render(p, err);
	plot_free(p);
	free(rows);
	free(nrows);
	return rc;
}

/* Figure 1: the apogee against Cd, the tracked apogee marked. */
static int plot_figure1(const char *out, const double *sweep, size_t n, double tracked,
			const char *title, struct ad_error *err)
{
	struct plot *p = NULL;
	const char *dat;
	char t[600];
	int rc = plot_new(out, &p, err);

	if (!rc)
		rc = plot_data(p, sweep, n, 2, &dat, err);
	if (!rc)
		rc = plot_cmd(p, "set title %s noenhanced\n"
			      "set xlabel \"drag coefficient Cd\"\nset ylabel \"peak altitude (m)\"\n"
			      "set grid\n", plot_quote(t, sizeof(t), title));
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

/* --plot: Figure 1 with --sweep, else Figure 2; 0 or the plot's error (err). */
static int make_plot(const struct report *rp, struct ad_error *err)
{
	char title[600];

	if (rp->run.n_sweep) {
		snprintf(title, sizeof(title), "%s, %s: peak altitude vs drag coefficient "
			 "(Gearhart 1992, Figure 1)", rp->vi.v.name, rp->m.name);
		return plot_figure1(rp->a.plot, rp->run.sweep, rp->run.n_sweep,
				    given(rp->a.fit_apogee) ? rp->a.fit_apogee : NAN, title, err);
	}
	snprintf(title, sizeof(title), "%s, %s: altitude and velocity (Gearhart 1992, Figure 2)",
		 rp->vi.v.name, rp->m.name);
	return plot_figure2(rp->a.plot, &rp->run, title, err);
}

/* ---- main ------------------------------------------------------------------- */

/* Motor, vehicle, site and flights found (the store opened when needed). */
static int load(struct report *rp, struct store **st)
{
	int rc;

	if ((rc = load_motor(&rp->a, st, &rp->m)) || (rc = load_vehicle(&rp->a, st, &rp->vi)))
		return rc;
	site_of(&rp->a, &rp->site);
	if (rp->a.fit_cd && !given(rp->a.fit_apogee))
		return load_flights(&rp->a, *st, &rp->vi, &rp->m, &rp->site, &rp->ff, &rp->w);
	return 0;
}

/* The prediction of everything asked; 0 or the exit status. */
static int run(struct report *rp)
{
	struct predict_run_request q = { 0 };
	struct ad_error err = CLI_ERROR;

	run_motor_of(&rp->m, &q.motor);
	run_vehicle_of(&rp->a, &rp->vi.v, &q.vehicle);
	q.rho_kg_m3 = rp->site.rho;
	q.temp_f = rp->site.temp_f;
	q.g_mps2 = rp->site.g;
	q.optimize_mass = rp->a.optimize;
	q.caporaso = rp->a.caporaso;
	q.numeric = rp->a.numeric;
	q.const_thrust = rp->a.c_thrust;
	q.const_mass = rp->a.c_mass;
	q.const_rho = rp->a.c_rho;
	q.record_steps = rp->a.plot && !rp->a.sweep.n;
	q.sweep_from = rp->a.sweep.from;
	q.sweep_step = rp->a.sweep.step;
	q.sweep_n = rp->a.sweep.n;
	q.fit_cd = rp->a.fit_cd;
	q.fit_apogee_m = rp->a.fit_apogee;
	q.flights = rp->ff.pf;
	q.n_flights = rp->ff.n;
	if (predict_run(&q, &rp->run, &err))
		return cli_fail_err(&err);
	return 0;
}

/* --save-cd: the fitted Cd onto the vehicle, with how it was found. */
static int save_cd(const struct report *rp, struct store *st)
{
	struct ad_error err = CLI_ERROR;
	char how[128];

	if (given(rp->a.fit_apogee))
		snprintf(how, sizeof(how), "flight fit (one apogee, %.0f m)", rp->a.fit_apogee);
	else
		snprintf(how, sizeof(how), "flight fit (%zu flight%s, rms %.1f m)", rp->ff.n,
			 rp->ff.n == 1 ? "" : "s", rp->run.fit.rms_residual_m);
	if (store_set_vehicle_cd(st, rp->vi.v.id, rp->run.fitted_cd, how, &err))
		return cli_fail_err(&err);
	return 0;
}

/* The numbers, the warnings, then the plot (its failure is said last). */
static int report_out(const struct report *rp)
{
	struct ad_error err = CLI_ERROR;
	int rc = 0, plot_rc;

	if (rp->a.json) {
		rc = print_json(rp);
	} else {
		print_inputs(rp);
		print_table(rp);
		print_analyses(rp);
		fflush(stdout);
	}
	for (int i = 0; i < rp->w.n; i++)
		cli_warn("%s", rp->w.text[i]);
	for (int i = 0; i < rp->run.n_warnings; i++)
		cli_warn("%s", rp->run.warnings[i]);
	plot_rc = rp->a.plot ? make_plot(rp, &err) : 0;
	return cli_plot_finish(plot_rc, &err) ? CLI_PLOT_FAILED : rc;
}

int cmd_predict(int argc, char **argv)
{
	struct report *rp = calloc(1, sizeof(*rp));
	struct store *st = NULL;
	struct cli_parsed p;
	struct args *a;
	int rc;

	if (!rp)
		return cli_fail(1, "out of memory");
	a = &rp->a;
	a->thrust = a->burn = a->mmass = a->pmass = NAN;
	a->mass = a->diam = a->cd = a->k = a->inertia = a->k1 = a->k2 = NAN;
	a->nozzle = a->guide = NAN;
	a->temp_f = a->temp_c = a->site_alt = a->rho = a->fit_apogee = NAN;
	motor_curve_init(&rp->m.curve);
	rc = cli_parse(&spec_predict, argc, argv, a, &p);
	if (!rc) {
		a->fit_cd = cli_given(&p, "fit-cd");
		if (given(a->temp_c))
			a->temp_f = a->temp_c * 9.0 / 5.0 + 32.0;
		cli_parsed_free(&p);
		rc = check_args(a);
	}
	if (!rc && !(rc = load(rp, &st)) && !(rc = run(rp)) && !(rc = a->save_cd ? save_cd(rp, st) : 0))
		rc = report_out(rp);
	predict_run_free(&rp->run);
	flights_free(&rp->ff);
	motor_curve_free(&rp->m.curve);
	if (st)
		store_close(st);
	free(rp);
	return rc;
}

AD_COMMAND(predict, "closed-form flight prediction: apogee, delay, Cd fit, optimum mass");
