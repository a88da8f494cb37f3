/*
 * thrust.h - reduction of a static-test force record to the numbers a
 * certifying body computes (reference/static-test.md): tare, drift and
 * mass-loss corrections, 5 %-of-peak burn window, impulses, average and
 * peak thrust, impulse class and designation, Isp, impulse uncertainty.
 */
#ifndef AN_THRUST_H
#define AN_THRUST_H

#include <stddef.h>

#include "common/err.h"

/* Ignition/burnout threshold, fraction of peak (ThrustCurve, OpenRocket MARGINAL_THRUST). */
#define THRUST_BURN_FRACTION 0.05

struct thrust_options {
	double tare_window_s;	/* pre-ignition window for the tare; 0: auto */
	int drift_correction;	/* fit a line through pre and post windows */
	double post_window_s;	/* post-burn window length; 0: auto */
	double prop_mass_kg;	/* > 0: Isp, and mass loss if mass_loss set */
	int mass_loss;		/* vertical stand: motor weight falls with burned impulse */
	double delay_s;		/* < 0 unknown; >= 0 delay; THRUST_DELAY_PLUGGED */
	double cal_rel_uncertainty;	/* relative standard uncertainty of the calibration slope */
	/* filter: 0 none, else low-pass cutoff or notch centre (Hz) */
	int filter_kind;	/* THRUST_FILTER_NONE / LOWPASS / NOTCH */
	double filter_hz;
	double notch_width_hz;
};

#define THRUST_DELAY_UNKNOWN (-1.0)
#define THRUST_DELAY_PLUGGED (-2.0)
enum { THRUST_FILTER_NONE = 0, THRUST_FILTER_LOWPASS, THRUST_FILTER_NOTCH };

struct thrust_result {
	size_t samples;
	double rate_hz;
	double tare_n;			/* subtracted zero */
	double drift_n_per_s;		/* 0 unless drift correction */
	double total_impulse_ns;	/* whole curve after tare */
	double window_impulse_ns;	/* inside [ignition, burnout] */
	double ignition_time_s, burnout_time_s, burn_time_s;
	double average_thrust_n;	/* window impulse / burn time */
	double peak_thrust_n, peak_time_s;
	char impulse_class[8];		/* "1/8A" .. "O", "P", ... */
	double percent_of_class;	/* (I - lower) / (upper - lower) * 100 (ThrustCurve) */
	char designation[32];		/* "I65-15", "J140-P", "G40" */
	double isp_s;			/* NAN when prop mass unknown */
	double impulse_uncertainty_ns;	/* standard uncertainty (k = 1) */
	double stand_frequency_hz;	/* NAN when no ringing found */
	double noise_rms_n;		/* from the tare window */
	/* extensions (docs/analysis.md) */
	int uniform;			/* every step within 10 % of the mean step */
	int filtered;			/* the --filter was applied */
	double tare_uncertainty_n;	/* standard uncertainty of the tare */
	size_t tare_samples;		/* kept in the tare window; 0: no tare */
	size_t tare_outliers;		/* rejected by the MAD cut */
	double tare_start_s, tare_end_s;
	double post_start_s, post_end_s;	/* drift correction's window */
	double mass_loss_n;		/* prop mass x g0 restored over the burn */
	double ring_snr_db, ring_amplitude_n;	/* of the ringing peak */
	double thrust_start_s, thrust_end_s;	/* total-impulse region */
	double class_lower_ns, class_upper_ns;
	size_t window_samples;		/* samples in the total-impulse region */
	double u_cal_ns, u_noise_ns, u_tare_ns;	/* parts of the uncertainty */
};

/* Notch width when none is given (Hz). */
#define THRUST_NOTCH_WIDTH_HZ 2.0

void thrust_options_default(struct thrust_options *o);

/*
 * Analyses force f_n[i] at times t_s[i] (strictly increasing, n points).
 * The arrays are not modified; the corrected force (tare, drift, mass
 * loss, filter as asked) goes to corrected_n if non-NULL (n values; also
 * used as scratch, undefined on error). Errors, with the detail in err:
 * AD_ERR_RANGE (fewer than 3 samples; no post-burn window for drift),
 * AD_ERR_FORMAT (non-finite or non-increasing input), AD_ERR_ARG (mass
 * loss without a propellant mass; filter on non-uniform sampling or out
 * of band), AD_ERR_NUMERIC (no thrust, a reversed cell, no class). Every
 * definition: docs/analysis.md.
 */
int thrust_analyse(const double *t_s, const double *f_n, size_t n,
		   const struct thrust_options *o, struct thrust_result *r,
		   double *corrected_n, struct ad_error *err);

/*
 * The 5 %-of-peak burn window of a piecewise-linear curve (t_s strictly
 * increasing, n >= 2): peak and its time, ignition = first rise through
 * fraction * peak, burnout = last fall through it, both interpolated
 * linearly between samples (a curve that starts or ends above the
 * threshold starts or ends its window at its first or last time), and
 * the trapezoid impulse inside [ignition, burnout] with the partial
 * segments at both ends integrated exactly. Any output pointer may be
 * NULL. AD_ERR_NUMERIC when the peak is not positive.
 */
int thrust_burn_window(const double *t_s, const double *f_n, size_t n,
		       double fraction, double *ignition_s, double *burnout_s,
		       double *window_impulse_ns, double *peak_n, double *peak_time_s);

/*
 * Trapezoid integral of the piecewise-linear f(t) over [a_s, b_s]
 * (clipped to the curve's time span), N s.
 */
double thrust_integrate(const double *t_s, const double *f_n, size_t n,
			double a_s, double b_s);

/*
 * NAR impulse class of a total impulse (intervals (lower, upper], class
 * index = ceil(log2(I / 1.25)) above 1.25 N s). Writes "1/8A".."O", "P"...
 * into buf; *lower and *upper (may be NULL) get the class bounds.
 */
int thrust_impulse_class(double impulse_ns, char *buf, size_t size,
			 double *lower, double *upper);
/* Designation: class letter + rounded average thrust + "-" delay / "-P". */
void thrust_designation(const char *klass, double average_thrust_n, double delay_s,
			char *buf, size_t size);

#endif
