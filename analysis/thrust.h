/*
 * thrust.h - reduction of a static-test force record to the numbers a
 * certifying body computes (reference/static-test.md): tare, drift and
 * mass-loss corrections, 5 %-of-peak burn window, impulses, average and
 * peak thrust, impulse class and designation, Isp, impulse uncertainty.
 */
#ifndef AN_THRUST_H
#define AN_THRUST_H

#include <stddef.h>

#include "analysis/curve.h"
#include "analysis/stand.h"
#include "common/err.h"

/* Ignition/burnout threshold, fraction of peak (analysis/curve.h). */
#define THRUST_BURN_FRACTION CURVE_BURN_FRACTION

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
	/*
	 * Stand compensation (docs/analysis.md): THRUST_COMP_NONE leaves the
	 * stand's response in the curve; THRUST_COMP_AUTO takes it out with
	 * the rig's f_n and zeta (stand_fn_hz > 0, source "rig"), else with
	 * the ringing detected in the record (source "detected"), else says
	 * why not (source "none", a warning).
	 */
	int compensation;
	double stand_fn_hz;	/* the rig's [stand] natural_frequency_hz; 0: none */
	double stand_zeta;	/* the rig's [stand] damping_ratio */
	double comp_lowpass_hz;	/* > 0: the cut-off; 0: STAND_LOWPASS_REL x f_n */
	int motor_file;		/* the record is a motor file's curve: plain crossing */
};

#define THRUST_DELAY_UNKNOWN CURVE_DELAY_UNKNOWN
#define THRUST_DELAY_PLUGGED CURVE_DELAY_PLUGGED
enum { THRUST_FILTER_NONE = 0, THRUST_FILTER_LOWPASS, THRUST_FILTER_NOTCH };
enum { THRUST_COMP_NONE = 0, THRUST_COMP_AUTO };
/* A rig's stand frequency that differs from the ringing in the record by
 * more than this is named in a warning (a tap on the unloaded stand reads
 * higher than the loaded stand rings). */
#define THRUST_COMP_DISAGREE_REL 0.05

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
	size_t crossing_run;		/* the crossing rule: 1 plain, 3 the noise guard */
	/* stand compensation */
	double peak_raw_n;		/* peak of the corrected record before it */
	int compensated;
	char comp_source[12];		/* "rig", "detected", "none" */
	double comp_frequency_hz;	/* f_n used; NAN when none */
	double comp_damping_ratio;	/* zeta used; NAN when none */
	double comp_lowpass_hz;		/* the cut-off; NAN when none */
	double comp_noise_gain;		/* stand_noise_gain of the compensation */
	double comp_noise_rms_n;	/* noise of the compensated tare window (NAN) */
	double ring_damping_ratio;	/* zeta of the detected ringing; NAN */
	double ring_natural_hz;		/* its f_n = f_d / sqrt(1 - zeta^2); NAN */
	/* whether the record holds the whole burn */
	int complete;
	char end_reason[320];		/* why not ("" when complete) */
	struct curve_stats curve;	/* the curve module's numbers (the same as above) */
};

/* Notch width when none is given (Hz). */
#define THRUST_NOTCH_WIDTH_HZ 2.0

void thrust_options_default(struct thrust_options *o);

/*
 * Analyses force f_n[i] at times t_s[i] (strictly increasing, n points).
 * The arrays are not modified; the corrected force (tare, drift, mass
 * loss, stand compensation, filter as asked) goes to corrected_n if
 * non-NULL (n values; also used as scratch, undefined on error). A record
 * that starts or ends during the burn is analysed with a warning and
 * r->complete = 0, r->end_reason saying so. Errors, with the detail in
 * err: AD_ERR_RANGE (fewer than 3 samples; no post-burn window for
 * drift), AD_ERR_FORMAT (non-finite or non-increasing input), AD_ERR_ARG
 * (mass loss without a propellant mass; filter on non-uniform sampling or
 * out of band), AD_ERR_NUMERIC ("no burn found: ..." with the peak seen
 * and the threshold; a reversed cell; no class). Every
 * definition: docs/analysis.md.
 */
int thrust_analyse(const double *t_s, const double *f_n, size_t n,
		   const struct thrust_options *o, struct thrust_result *r,
		   double *corrected_n, struct ad_error *err);

/*
 * thrust_analyse that also gives the curve before the stand compensation
 * (tare, drift, mass loss applied: the "raw" curve of a plot) in
 * uncompensated_n (n values, may be NULL); corrected_n is the compensated
 * one. With compensation off the two are equal.
 */
int thrust_analyse_curves(const double *t_s, const double *f_n, size_t n,
			  const struct thrust_options *o, struct thrust_result *r,
			  double *corrected_n, double *uncompensated_n, struct ad_error *err);

/*
 * The export of an analysed record (curve_export): the corrected curve
 * corrected_n of thrust_analyse at t_s, reduced to max_points (0: 32)
 * written points, the impulse kept within max(0.2 %, r's uncertainty).
 */
int thrust_export(const double *t_s, const double *corrected_n, size_t n,
		  const struct thrust_result *r, size_t max_points, struct motor_curve *out,
		  struct curve_export_report *rep, struct ad_error *err);

/*
 * Transitional names of the curve module's functions (analysis/curve.h),
 * for the database (analysis/db/store_record.c) and its tests until they
 * call curve_* themselves.
 */
static inline int thrust_burn_window(const double *t_s, const double *f_n, size_t n,
				     double fraction, double *ignition_s, double *burnout_s,
				     double *window_impulse_ns, double *peak_n,
				     double *peak_time_s)
{
	struct curve_window w;
	int rc = curve_burn_window(t_s, f_n, n, fraction, 1, &w, NULL);

	/* every output is written, zero on error (as curve_burn_window's) */
	if (ignition_s)
		*ignition_s = w.ignition_s;
	if (burnout_s)
		*burnout_s = w.burnout_s;
	if (window_impulse_ns)
		*window_impulse_ns = w.window_impulse_ns;
	if (peak_n)
		*peak_n = w.peak_n;
	if (peak_time_s)
		*peak_time_s = w.peak_time_s;
	return rc;
}

static inline double thrust_integrate(const double *t_s, const double *f_n, size_t n,
				      double a_s, double b_s)
{
	return curve_integrate(t_s, f_n, n, a_s, b_s);
}

static inline int thrust_impulse_class(double impulse_ns, char *buf, size_t size,
				       double *lower, double *upper)
{
	return curve_impulse_class(impulse_ns, buf, size, lower, upper);
}

static inline void thrust_designation(const char *klass, double average_thrust_n,
				      double delay_s, char *buf, size_t size)
{
	curve_designation(klass, average_thrust_n, delay_s, buf, size);
}

#endif
