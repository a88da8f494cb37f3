/*
 * predict.h - flight-performance prediction of a single-stage rocket.
 *
 * The closed form is Gearhart's (seed 000, "Approximate Closed-Form
 * Flight Performance Prediction Equations", 1992, after Malewicki and
 * Fehskens 1968), eqs 1-19: vertical flight, constant average thrust F
 * for the burn time t_b, constant average boost mass, drag k v^2 with
 * constant Cd, constant density and g at the pad. Beside it:
 *   - Caporaso's older approximation (seed 001), for comparison only;
 *   - a numerical integration (GSL odeiv2, error-controlled) of the same
 *     vehicle with the motor's thrust curve, mass falling with burned
 *     impulse and density falling with altitude, to show how large the
 *     closed form's assumptions are;
 *   - Cd fitted from tracked apogees, the optimum empty mass, the apogee
 *     at a motor's offered delays, and Mandell's dynamic stability
 *     (reference/dynamic-stability.md) along the flight.
 *
 * All quantities SI (kg, m, s, N) unless the name says otherwise. The
 * library never prints; the warnings a user must see are returned as
 * flags (PREDICT_WARN_*), the command words them.
 */
#ifndef AN_PREDICT_H
#define AN_PREDICT_H

#include <stddef.h>

#include "common/err.h"

/* Constant of the exponential density fit of seed 000 eq 19, m. */
#define PREDICT_DENSITY_SCALE_M 10243.0
/* Sea-level standard density and temperature of eq 19 (1.225 kg/m^3, 518.67 R). */
#define PREDICT_RHO0_KG_M3 1.225
#define PREDICT_T0_RANKINE 518.67
/* Dry air: ratio of specific heats and specific gas constant (ISA, ICAO Doc 7488). */
#define PREDICT_GAMMA_AIR 1.4
#define PREDICT_R_AIR_J_KGK 287.05
/* Mach number above which constant Cd is no longer a fair assumption (seed 000, assumption 5). */
#define PREDICT_MACH_LIMIT 0.8
/* Thrust-to-weight below which the launch is slow off the guide (common HPR rule: 5:1). */
#define PREDICT_MIN_THRUST_TO_WEIGHT 5.0

/* Everything the closed form needs. */
struct predict_input {
	/* motor: average thrust, burn time, initial and propellant mass */
	double thrust_n;
	double burn_time_s;
	double motor_mass_kg;
	double prop_mass_kg;
	/* vehicle: launch mass without motor (eq 2), max body diameter, Cd */
	double empty_mass_kg;
	double diameter_m;
	double cd;
	/* site */
	double rho_kg_m3;
	double g_mps2;
	/*
	 * > 0: use this drag constant instead of (pi/8) rho Cd d^2 (eq 4),
	 * e.g. the article's rounded k = 0.000730; diameter and Cd are then
	 * not needed. 0: compute it.
	 */
	double k_kg_per_m;
};

/* Sets the site to standard sea level (eq 19 at 59 F, 0 m), g = 9.80665, rest 0. */
void predict_input_init(struct predict_input *in);

enum {
	PREDICT_WARN_LOW_TW = 1 << 0,	/* F / (m0 g) < PREDICT_MIN_THRUST_TO_WEIGHT */
	PREDICT_WARN_STICKS = 1 << 1,	/* F > m g (average) but F <= m0 g (initial) */
};

/* The article's table. */
struct predict_result {
	double avg_boost_mass_kg;	/* m, eq 2 */
	double burnout_mass_kg;		/* m_b, eq 10 */
	double launch_mass_kg;		/* m_empty + m_motor */
	double k_kg_per_m;		/* eq 4 (or the given k) */
	double thrust_to_weight;	/* F / (launch mass g) */
	double boost_terminal_mps;	/* sqrt((F - m g) / k) */
	double boost_rate_per_s;	/* sqrt((F - m g) k) / m, the argument of eqs 6/8 per second */
	double coast_terminal_mps;	/* sqrt(m_b g / k), also the descent terminal speed */
	double burnout_velocity_mps;	/* eq 6 at t_b */
	double burnout_altitude_m;	/* eq 8 at t_b */
	double coast_time_s;		/* eq 13: the optimum delay */
	double coast_height_m;		/* apogee - burnout altitude */
	double apogee_m;		/* eq 17 */
	double time_to_apogee_s;	/* eq 14 */
	unsigned warnings;		/* PREDICT_WARN_* */
};

/*
 * Eqs 2, 4, 6, 8, 10, 13, 14, 17. Errors (AD_ERR_RANGE, message says
 * which input): thrust, burn time, diameter, Cd, rho or g not > 0
 * (diameter and Cd only when k is computed), a mass negative or not
 * finite, propellant heavier than the motor. No liftoff (F <= m g with
 * the average boost mass m): AD_ERR_NUMERIC, "no liftoff: ..." - never
 * a NaN in *r. Computed without allocation; safe to call in a loop.
 */
int predict_closed_form(const struct predict_input *in, struct predict_result *r,
			struct ad_error *err);

/* Eq 4: k = (pi/8) rho Cd d^2, kg/m. */
double predict_drag_k(double rho_kg_m3, double cd, double diameter_m);
/* Eq 19: density at a site of altitude alt_m and temperature temp_f (Fahrenheit), kg/m^3. */
double predict_density_eq19(double temp_f, double site_alt_m);
/* Speed of sound sqrt(gamma R T) at temp_k (kelvin), m/s: 353.5 at 100 F. */
double predict_speed_of_sound(double temp_k);
double predict_fahrenheit_to_kelvin(double temp_f);

/*
 * State at time t_s after launch on the closed-form trajectory of a
 * successful predict_closed_form(): eqs 6/8 in boost, 15/16 in coast,
 * and after apogee the drag-braked fall from rest (m_b dv/dt = -m_b g +
 * k v^2, v = -v_tc tanh, drop (m_b/k) ln cosh), so that a late ejection
 * gets a downward (negative) velocity. t_s < 0 gives the pad.
 */
void predict_state_at(const struct predict_input *in, const struct predict_result *r,
		      double t_s, double *altitude_m, double *velocity_mps);

/*
 * Parses a delay list as motors give it ("5-10-15", "6,10,14", "10",
 * "P" or "0" for plugged) into delays_s (at most max values, sorted).
 * Returns the count (0 for plugged or empty) or AD_ERR_FORMAT.
 */
int predict_parse_delays(const char *text, double *delays_s, size_t max);

/*
 * Of the n offered delays (from burnout), the one nearest the coast
 * time; its deployment time, altitude and velocity (negative: falling)
 * go to *deploy_*. Returns the index, or AD_ERR_NOTFOUND when n == 0.
 */
int predict_nearest_delay(const struct predict_input *in, const struct predict_result *r,
			  const double *delays_s, size_t n, double *delay_s,
			  double *deploy_altitude_m, double *deploy_velocity_mps);

/*
 * Cd such that the closed-form apogee equals apogee_m (in->cd ignored;
 * in->k_kg_per_m must be 0 so that k follows Cd). The apogee falls
 * monotonically with Cd, so the root is bracketed and found by Brent's
 * method to 1e-12 relative. An apogee above the vacuum apogee (Cd = 0)
 * or a vehicle that does not lift off: AD_ERR_NUMERIC with a message.
 */
int predict_fit_cd(const struct predict_input *in, double apogee_m, double *cd,
		   struct ad_error *err);

/* A tracked flight for the least-squares Cd. */
struct predict_flight {
	struct predict_input in;	/* its motor, mass, site (cd ignored) */
	double apogee_m;		/* tracked */
	double sigma_m;			/* tracking standard error; <= 0: unweighted */
};

struct predict_cd_fit {
	size_t n;
	double cd;			/* least squares over all flights */
	double cd_stderr;		/* from the Jacobian and the residual scatter (n >= 2) */
	double cd_min, cd_max;		/* the single-flight fits */
	double cd_mean, cd_stddev;	/* of the single-flight fits (stddev: n >= 2, else 0) */
	double rms_residual_m;		/* apogee residual at the fitted Cd */
};

/*
 * Least-squares Cd over n >= 1 flights: minimises sum ((y_i(Cd) -
 * apogee_i) / sigma_i)^2 with each y_i the closed-form apogee of flight
 * i. Each residual falls with Cd, so the minimum lies between the
 * smallest and largest single-flight Cd; it is found there by Brent's
 * method (gsl_min). per_flight_cd (may be NULL) receives the n
 * single-flight Cd values.
 */
int predict_fit_cd_flights(const struct predict_flight *flights, size_t n,
			   struct predict_cd_fit *fit, double *per_flight_cd,
			   struct ad_error *err);

/*
 * Empty mass that maximises the closed-form apogee with k fixed (the
 * vehicle's k from in, or in->k_kg_per_m), searched over [0, the mass at
 * which F = m g): a coarse scan, then Brent's minimiser (gsl_min) in the
 * bracket around the best point to about 1e-8 relative. An optimum at zero empty
 * mass (a very soft motor) is returned as 0 with *at_bound = 1.
 */
int predict_optimum_mass(const struct predict_input *in, double *empty_mass_kg,
			 double *apogee_m, int *at_bound, struct ad_error *err);

/*
 * Caporaso's approximation (seed 001), in any consistent unit system
 * (his example: ounces, oz s^2/ft, ft, s). m is the average and m_b the
 * burnout mass, k the drag factor, g gravity:
 *   V_b = t_b (F - m g) / sqrt(m^2 + k t_b^2 (F - m g))
 *   X_b = (-m + sqrt(m^2 + k t_b^2 (F - m g))) / k
 *   H_c = (m_b / 2k) ln(k V_b^2 / (m_b g) + 1),  t_c as eq 13
 * The printed derivation puts m_b in the roots; the average mass m is the
 * reading that reproduces his V_b = 366 ft/s. His X_b = 351 ft and
 * H_c = 910 ft cannot both follow from his own inputs (docs/predict.md).
 */
struct predict_caporaso {
	double burnout_velocity;
	double burnout_altitude;
	double coast_height;
	double coast_time_s;
	double apogee;
};
int predict_caporaso(double thrust, double avg_mass, double burnout_mass, double k,
		     double burn_time_s, double g, struct predict_caporaso *out,
		     struct ad_error *err);

/*
 * The closed form's motor from a thrust curve (n points t_s, f_n, the
 * (0,0) point implied before the first), by the definitions of
 * reference/static-test.md that `aerodaq thrust` uses: burn time from
 * the first rise above to the last fall below 5 % of peak
 * (curve_stats of analysis/curve.h, interpolated on the segments), average
 * thrust = impulse inside that window / burn time. Any output pointer may
 * be NULL. A curve without points, with non-increasing times, negative
 * or no thrust: AD_ERR_FORMAT.
 */
int predict_curve_average(const double *t_s, const double *f_n, size_t n,
			  double *average_thrust_n, double *burn_time_s,
			  double *window_impulse_ns, double *total_impulse_ns,
			  struct ad_error *err);

/* ---- numerical integration ---- */

enum predict_thrust_model {
	PREDICT_THRUST_CONSTANT = 0,	/* the average F for t_b (the closed form's) */
	PREDICT_THRUST_CURVE,		/* piecewise-linear curve from (0,0) */
};

struct predict_numeric_options {
	int thrust_model;		/* PREDICT_THRUST_* */
	const double *curve_t_s;	/* CURVE: n points, strictly increasing, t > 0 */
	const double *curve_f_n;
	size_t curve_n;
	/*
	 * 1: mass m during boost and m_b in coast, as the closed form
	 * (eqs 2, 10); 0: m0 - m_prop * (burned impulse / total impulse).
	 */
	int constant_mass;
	/* 1: rho of the pad throughout; 0: rho_pad exp(-h / 10243) (eq 19's fit). */
	int constant_density;
	double rel_tol;			/* step error control; 0: 1e-10 */
	int record_steps;		/* 1: keep every accepted step (for plots) */
};

void predict_numeric_options_init(struct predict_numeric_options *o);

struct predict_numeric_result {
	double burnout_time_s;		/* end of thrust */
	double burnout_velocity_mps;
	double burnout_altitude_m;
	double max_velocity_mps;
	double max_velocity_time_s;
	double max_velocity_altitude_m;
	double apogee_m;
	double time_to_apogee_s;
	double liftoff_time_s;		/* first instant thrust exceeds weight */
	/* trajectory when record_steps (owned: predict_numeric_result_free) */
	size_t n_samples;
	double *sample_t_s, *sample_alt_m, *sample_vel_mps;
};

/*
 * Integrates m dv/dt = F(t) - m g - k(h) v |v| from the pad (the rocket
 * rests on the pad while thrust does not exceed weight) through apogee,
 * with gsl_odeiv2 rk8pd under relative and absolute error control; the
 * apogee (v = 0) is located by one final step with v as the independent
 * variable. The curve is integrated knot by knot so that no step straddles
 * a kink. in->thrust_n and in->burn_time_s are used by the CONSTANT model;
 * the CURVE model takes the burn time from the curve. k, masses, rho and
 * g come from in as in predict_closed_form(). Never lifts off:
 * AD_ERR_NUMERIC.
 */
int predict_numeric(const struct predict_input *in, const struct predict_numeric_options *o,
		    struct predict_numeric_result *r, struct ad_error *err);
void predict_numeric_result_free(struct predict_numeric_result *r);

/* ---- dynamic stability along the flight (reference/dynamic-stability.md) ---- */

struct predict_stability_vehicle {
	double inertia_kgm2;		/* I_L about the CG */
	double k1_m3;			/* C1 / (1/2 rho V^2) */
	double k2_m4;			/* C2 / (1/2 rho V) (aerodynamic) */
	double nozzle_to_cg_m;		/* nozzle exit to CG (L_ne - W); <= 0: unknown, no jet damping */
};

enum predict_zeta_band {
	PREDICT_BAND_UNSTABLE = 0,	/* C1 <= 0: no corrective moment */
	PREDICT_BAND_DIVERGENT,		/* zeta <= 0 */
	PREDICT_BAND_SEVERE,		/* 0 < zeta < 0.02: severely underdamped */
	PREDICT_BAND_MARGINAL,		/* 0.02 <= zeta < 0.05 */
	PREDICT_BAND_OK,		/* 0.05 <= zeta <= 1 */
	PREDICT_BAND_OVERDAMPED,	/* zeta > 1: no oscillation, slow to realign */
};

struct predict_stability_point {
	double speed_mps, rho_kg_m3, mass_flow_kg_s;
	double c1_nm_per_rad;		/* K1 1/2 rho V^2 */
	double c2_nms_per_rad;		/* K2 1/2 rho V + mdot (L_ne - W)^2 */
	double c2_jet_nms_per_rad;	/* the jet part of c2 */
	double natural_freq_rad_s;	/* sqrt(C1 / I_L); 0 when C1 <= 0 */
	double natural_freq_hz;
	double damping_ratio;		/* C2 / (2 sqrt(C1 I_L)); 0 when C1 <= 0 */
	int band;			/* enum predict_zeta_band (OpenRocket's bands, users.md) */
};

/* Mandell's C1, C2, w_n, zeta at one speed, density and propellant mass flow. */
int predict_stability_at(const struct predict_stability_vehicle *v, double speed_mps,
			 double rho_kg_m3, double mass_flow_kg_s,
			 struct predict_stability_point *p, struct ad_error *err);
/* "unstable", "divergent", "severely underdamped", "marginal", "ok", "overdamped". */
const char *predict_band_name(int band);

/*
 * Launch-guide exit on the closed-form boost: time and speed when eq 8
 * reaches guide_length_m (> 0, below the burnout altitude, else
 * AD_ERR_RANGE).
 */
int predict_guide_exit(const struct predict_input *in, const struct predict_result *r,
		       double guide_length_m, double *time_s, double *speed_mps,
		       struct ad_error *err);

#endif
