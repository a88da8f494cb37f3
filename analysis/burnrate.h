/*
 * burnrate.h - a propellant's burn-rate law r = a P^n (Saint-Robert /
 * Vieille; r in m/s, P absolute in Pa) from static firings of BATES
 * grains: the mass-flow method (Nakka, "Burn Rate Determination from
 * Static Test Pressure Measurement", nakka-rocketry.net/ptburn.html;
 * Sutton & Biblarz ch. 12) turns every instant of a firing's steady part
 * into a point (P, r); the points of all firings are fitted by least
 * squares in log space, with standard errors; Nakka's single-point method
 * (web thickness over the web burn time at the mean pressure) is given
 * beside it for each firing. docs/custom-motors.md states the method.
 * Nothing here prints or exits.
 */
#ifndef AN_BURNRATE_H
#define AN_BURNRATE_H

#include <stddef.h>

#include "analysis/chamber.h"
#include "common/err.h"
#include "common/grain.h"

/*
 * The steady part of a burn: the pressure's rise above ambient at least
 * this fraction of its peak rise (the ignition transient and the
 * tail-off below it are not quasi-steady).
 */
#define BURNRATE_STEADY_FRACTION 0.5
/* A point's pressure is the mean over this time around it (the noise's share, burnrate.c). */
#define BURNRATE_SMOOTH_S 0.005
/* Points within this fraction of the burnout regression are left out (A_b -> its last value). */
#define BURNRATE_BURNOUT_GUARD 1e-3

/* One firing: its trace and what is known of its motor. */
struct burnrate_input {
	const double *t_s;		/* strictly increasing */
	const double *p_abs_pa;		/* absolute pressure after the tare (chamber_analyse) */
	size_t n;
	const struct chamber_result *ch;	/* chamber_analyse's result of the same trace */
	struct grain_bates grain;
	double throat_m;		/* > 0 */
	double prop_mass_kg;		/* > 0 */
	double density_kg_m3;		/* > 0: given; 0: prop mass / grain volume */
	double steady_fraction;		/* 0: BURNRATE_STEADY_FRACTION */
};

/* What the method makes of one firing. */
struct burnrate_firing {
	double density_kg_m3;		/* used */
	double cstar_mps;		/* the firing's own, A_t int P dt / m_p */
	double burnt_fraction;		/* m_p / (rho V_grain): 1 when the density came from them */
	double impulse_rel_u;		/* the pressure impulse's relative standard uncertainty */
	size_t n_points;
	double *t_s, *p_pa, *r_mps;	/* the steady points (malloc'd; burnrate_firing_free) */
	double *x_m;			/* the regression at each point */
	double steady_start_s, steady_end_s;	/* first and last point */
	double p_min_pa, p_max_pa;
	/* Nakka's single-point method */
	double web_m;			/* grain_burnout_m: the web, or the ends' meeting */
	double sp_start_s;		/* the action start (10 % of the peak rise) */
	double sp_knee_s;		/* where web burnout begins */
	double sp_web_time_s;		/* knee - start */
	double sp_pressure_pa;		/* mean absolute pressure over the web time */
	double sp_burn_rate_mps;	/* web / web time */
};

/*
 * The points and the single-point figures of one firing. Errors:
 * AD_ERR_ARG (no throat, mass or grain), AD_ERR_NUMERIC (no steady
 * point: a trace that never reaches its steady level, a grain that does
 * not fit the pressure's integral). A density that makes the burnt
 * volume differ from the grain's by more than 5 % is warned about.
 */
int burnrate_firing_analyse(const struct burnrate_input *in, struct burnrate_firing *out,
			    struct ad_error *err);
void burnrate_firing_free(struct burnrate_firing *f);

/*
 * The knee of a falling trace: on [from_s, to_s] the sample of p farthest
 * above the chord between its values at the two times (the corner of a
 * plateau and its tail-off: it stands in for Sutton's aft tangent-bisector
 * point, a construction that depends on the plot's scales, and finds the
 * same corner on a sharp tail-off). Returns its time (from_s when the span
 * has no sample inside).
 */
double burnrate_knee_s(const double *t_s, const double *p, size_t n, double from_s, double to_s);

/* The law fitted to the points of every firing. */
struct burnrate_fit {
	double a, n;			/* r = a P^n, m/s and Pa */
	double a_stderr, n_stderr;
	double ln_a_stderr, cov_ln_a_n;
	double p_lo_pa, p_hi_pa;	/* the points' pressure range */
	double p_mid_pa;		/* sqrt(p_lo p_hi) */
	double r_mid_mps, r_mid_stderr_mps;	/* the law there */
	size_t points, firings;
	double residual_rms;		/* of ln r */
	double residual_autocorr;	/* lag-1, within firings */
	/*
	 * "cluster" (the scatter between firings) or "serial+ends" (the points'
	 * scatter, autocorrelated, and each firing's pressure-impulse
	 * uncertainty): the larger
	 */
	const char *stderr_method;
	/* the single points of every firing fitted the same way (NAN with fewer than 2) */
	double sp_a, sp_n;
};

/*
 * Fits ln r = ln a + n ln P by least squares over every point of
 * firings[0..k). The covariance of (ln a, n) is the larger (by the
 * variance of n) of
 *   - the cluster-robust one, the firings as independent units (Liang &
 *     Zeger 1986, with the G/(G-1) (N-1)/(N-2) correction; 3 firings or
 *     more): the scatter between firings as it is;
 *   - the ordinary one inflated by (1 + rho)/(1 - rho) for the residuals'
 *     lag-1 autocorrelation rho within a firing (neighbouring instants of
 *     one trace are not independent), plus what each firing's
 *     pressure-impulse uncertainty (impulse_rel_u: r scales as 1 / int P dt)
 *     does to the fit as an offset of all its points: the scatter between
 *     firings as their noise and resolution predict it.
 * Errors: AD_ERR_NUMERIC with fewer than 3 points or a pressure range too
 * narrow to give n (all points at one pressure).
 */
int burnrate_fit(const struct burnrate_firing *firings, size_t k, struct burnrate_fit *fit,
		 struct ad_error *err);

#endif
