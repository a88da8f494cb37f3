/*
 * predict_run.h - one flight prediction as `aerodaq predict` reports it,
 * from the pieces of analysis/predict.h: the closed form (seed 000,
 * Gearhart 1992) for a motor, a vehicle and a site, with Mach at burnout,
 * the nearest offered delay, the optimum empty mass, a Cd sweep,
 * Caporaso's approximation and the numerical integration beside it (each
 * compared with the closed form in per cent), the dynamic stability at
 * guide exit, burnout and peak speed (Mandell), and the warnings a user
 * must see. Pure: the caller found the motor and vehicle (file, database,
 * options); nothing here reads or prints.
 */
#ifndef AN_PREDICT_RUN_H
#define AN_PREDICT_RUN_H

#include <stddef.h>

#include "analysis/predict.h"
#include "common/err.h"
#include "common/format/motor.h"

#define PREDICT_RUN_MAX_WARNINGS 16
#define PREDICT_RUN_MAX_SWEEP 10000
/* ISA sea-level standard temperature, the reference of eq 19 (518.67 R). */
#define PREDICT_STANDARD_TEMP_F 59.0

/* The motor as the closed form needs it. */
struct predict_run_motor {
	double thrust_n, burn_time_s, motor_mass_kg, prop_mass_kg;
	const double *delays_s;		/* offered delays from burnout (n_delays, may be 0) */
	size_t n_delays;
	const struct motor_curve *curve;	/* NULL or no points: no curve */
	double total_impulse_ns;	/* of the curve (its propellant flow) */
};

/* The vehicle; NAN where not known. */
struct predict_run_vehicle {
	double empty_mass_kg, diameter_m, cd;
	double k_kg_per_m;		/* > 0: fixed instead of (pi/8) rho Cd d^2 */
	double inertia_kgm2, k1_m3, k2_m4;	/* all three: stability along the flight */
	double nozzle_cg_m, guide_length_m;
};

struct predict_run_request {
	struct predict_run_motor motor;
	struct predict_run_vehicle vehicle;
	double rho_kg_m3, temp_f, g_mps2;	/* the site */
	int optimize_mass, caporaso, numeric;
	int const_thrust, const_mass, const_rho;	/* the integrator with the closed form's assumptions */
	int record_steps;		/* keep the integrator's steps (a plot) */
	double sweep_from, sweep_step;	/* Cd sweep: sweep_n values from sweep_from */
	size_t sweep_n;
	/*
	 * Cd from flights first (everything else is then for the fitted Cd):
	 * one tracked apogee (fit_apogee_m), else least squares over flights
	 * (predict_run_flight_input builds them).
	 */
	int fit_cd;
	double fit_apogee_m;		/* NAN: the flights */
	const struct predict_flight *flights;
	size_t n_flights;
};

/* One line of a comparison: the closed form's value, the other's, (a / b - 1) * 100. */
struct predict_run_row {
	const char *label;
	double a, b, pct;
};

struct predict_run_stab {
	const char *where;		/* "guide exit", "burnout", "peak speed" */
	double time_s, altitude_m;
	struct predict_stability_point p;
};

struct predict_run_report {
	double fitted_cd;		/* fit_cd */
	struct predict_cd_fit fit;	/* over the flights */
	double *flight_cd;		/* n_flights single-flight Cd values, owned */
	struct predict_input in;
	struct predict_result r;
	double sound_mps, mach;		/* at burnout */
	double delay_s, deploy_alt_m, deploy_vel_mps;	/* nearest offered delay; NAN none */
	double opt_mass_kg, opt_apogee_m;	/* optimize_mass */
	int opt_bound;
	double *sweep;			/* sweep_n (cd, apogee) pairs, owned */
	size_t n_sweep;
	struct predict_caporaso cap;
	struct predict_run_row caporaso_rows[4];	/* Caporaso / Gearhart */
	int have_numeric;
	struct predict_numeric_result nr;
	struct predict_run_row numeric_rows[4];		/* closed form / numeric */
	struct predict_run_stab stab[3];
	int n_stab;
	char warnings[PREDICT_RUN_MAX_WARNINGS][256];
	int n_warnings;
};

/* The closed form's input of the request (its Cd as given). */
void predict_run_input(const struct predict_run_request *q, struct predict_input *in);

/*
 * Everything the request asks for into out (predict_run_free, also after
 * an error). The closed form's errors (no liftoff, ...) and the fit's
 * (an unreachable apogee) are returned as they are.
 */
int predict_run(const struct predict_run_request *q, struct predict_run_report *out,
		struct ad_error *err);
void predict_run_free(struct predict_run_report *out);

/* A tracked flight's site and mass, for the Cd fit over stored flights; NAN unknown. */
struct predict_run_flight {
	double liftoff_mass_kg, diameter_m;
	double site_temperature_c, site_altitude_m;
	double apogee_m, apogee_error_pct;
};

/*
 * The fit's input for one flight with its motor: the empty mass from its
 * liftoff mass (else the vehicle's), its diameter (else the vehicle's),
 * its density by eq 19 at its own temperature and altitude where recorded
 * (the command's site where not; the command's density only when the
 * flight recorded neither), its tracking error as sigma.
 */
void predict_run_flight_input(const struct predict_run_motor *m,
			      const struct predict_run_vehicle *v,
			      const struct predict_run_flight *f, double site_temp_f,
			      double site_alt_m, double site_rho_kg_m3, double g_mps2,
			      struct predict_flight *out);

#endif
