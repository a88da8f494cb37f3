/*
 * curve.h - one thrust curve, one set of definitions: the 5 %-of-peak
 * burn window, total and window impulse, average and peak thrust, impulse
 * class and designation, and the reduction of a dense measured curve to
 * the points of an export (docs/analysis.md states every definition and
 * its source; reference summary: the certifying bodies' rules as
 * ThrustCurve.org and OpenRocket apply them).
 *
 * A curve is a piecewise-linear f(t) through (t_s[i], f_n[i]), t_s
 * strictly increasing. A motor file's curve (common/format/motor.h) has
 * its (0, 0) point implied; its interpolation is motor_thrust_at(), which
 * this module uses rather than a copy. Nothing here prints or exits.
 */
#ifndef AN_CURVE_H
#define AN_CURVE_H

#include <stddef.h>

#include "common/err.h"
#include "common/format/motor.h"

/* Ignition/burnout threshold, fraction of peak (ThrustCurve motorstats,
 * OpenRocket Motor.MARGINAL_THRUST = 0.05). */
#define CURVE_BURN_FRACTION 0.05
/* The noise guard of a dense recording: a rise through the threshold
 * counts as the ignition only when this many samples in a row are above
 * it (a one- or two-sample glitch in the pre-ignition noise is not). */
#define CURVE_GUARD_RUN 3
/* A record is dense, and gets the guard, from 10 samples per 100 ms on;
 * a sparser one (a motor file, an 80 Hz HX711 logger) has too few
 * samples in its rise for the guard, which would discard a genuine
 * crossing (Estes A8: 0.447 s instead of the 0.527 s of NFPA 1125,
 * ThrustCurve and OpenRocket). */
#define CURVE_DENSE_RATE_HZ 100.0
/* Written points of an export by default (the historic RASP limit). */
#define CURVE_EXPORT_POINTS 32
/* An export keeps the reported total impulse within 0.2 % (or the stated
 * impulse uncertainty where that is larger) and the burn time within 1 %. */
#define CURVE_EXPORT_IMPULSE_REL 0.002
#define CURVE_EXPORT_BURN_REL 0.01
/* Export values are rounded to what a RASP file customarily holds: thrust
 * to 1 mN, times to 0.1 ms (motor_write_eng then writes them exactly). */
#define CURVE_EXPORT_THRUST_RES_N 0.001
#define CURVE_EXPORT_TIME_RES_S 1e-4

/* ---- the elementary pieces ------------------------------------------ */

/*
 * Trapezoid integral of the piecewise-linear f(t) over [a_s, b_s]
 * (clipped to the curve's span; partial segments integrated exactly), N s.
 */
double curve_integrate(const double *t_s, const double *f_n, size_t n, double a_s,
		       double b_s);

/*
 * The crossing rule for a record sampled at rate_hz: CURVE_GUARD_RUN for
 * a dense recording, 1 (the plain first crossing) for a motor file
 * (motor_file != 0) or a record below CURVE_DENSE_RATE_HZ.
 */
size_t curve_guard_run(double rate_hz, int motor_file);

/* The 5 % window of a curve. */
struct curve_window {
	double ignition_s, burnout_s, burn_time_s;
	double window_impulse_ns;	/* inside [ignition, burnout] */
	double peak_n, peak_time_s;
	size_t peak_index;
	double threshold_n;		/* fraction x peak */
	int starts_in_burn;		/* the first sample is above the threshold */
	int ends_in_burn;		/* the last sample is above the threshold */
};

/*
 * The burn window of t_s/f_n (n >= 2): peak, ignition = first rise
 * through fraction x peak followed by min_run samples above it (the
 * peak's own run always counts), burnout = last fall through it preceded
 * by min_run samples above it, both interpolated linearly; a curve that
 * starts or ends above the threshold starts or ends its window at its
 * first or last time (and says so in starts_/ends_in_burn). AD_ERR_NUMERIC
 * "no burn found: ..." (with the peak seen) when the peak is not positive.
 */
int curve_burn_window(const double *t_s, const double *f_n, size_t n, double fraction,
		      size_t min_run, struct curve_window *w, struct ad_error *err);

/*
 * The total-impulse region: from the last zero crossing before ignition
 * to the first one after burnout (interpolated), or the record's ends:
 * the whole curve "to the last measurable thrust", without the noise and
 * residual offset of the rest of the record.
 */
void curve_thrust_region(const double *t_s, const double *f_n, size_t n,
			 double ignition_s, double burnout_s, double *start_s, double *end_s);

/*
 * Impulse delivered up to each sample, as a fraction of the impulse over
 * [start_s, end_s] (0 before start, 1 after end): the burned-propellant
 * fraction of the mass-loss model. phi has n values. AD_ERR_NUMERIC when
 * the impulse over the region is not positive.
 */
int curve_impulse_fraction(const double *t_s, const double *f_n, size_t n, double start_s,
			   double end_s, double *phi);

/*
 * NAR impulse class of a total impulse (intervals (lower, upper], class
 * index = ceil(log2(I / 1.25)) above 1.25 N s, boundaries exact). Writes
 * "1/8A".."O", "P"... into buf; *lower, *upper (may be NULL) get the
 * bounds. AD_ERR_RANGE for I <= 0, non-finite or beyond "Z".
 */
int curve_impulse_class(double impulse_ns, char *buf, size_t size, double *lower,
			double *upper);

/* Designation delays (curve_designation's delay_s). */
#define CURVE_DELAY_UNKNOWN (-1.0)
#define CURVE_DELAY_PLUGGED (-2.0)
/* Class + average thrust rounded half away from zero + "-delay" / "-P". */
void curve_designation(const char *klass, double average_thrust_n, double delay_s,
		       char *buf, size_t size);

/* ---- the statistics of a curve ----------------------------------- */

struct curve_stats {
	struct curve_window w;		/* ignition, burnout, peak ... */
	double total_impulse_ns;	/* over the total-impulse region */
	double thrust_start_s, thrust_end_s;	/* that region */
	double burn_time_s;		/* = w.burn_time_s */
	double average_thrust_n;	/* window impulse / burn time */
	double peak_thrust_n;		/* = w.peak_n */
	char impulse_class[8];
	double class_lower_ns, class_upper_ns;
	double percent_of_class;	/* (I - lower) / (upper - lower) x 100 (ThrustCurve) */
};

/*
 * Every number of a record's curve with the crossing rule min_run
 * (curve_guard_run). Errors, with the detail in err: AD_ERR_NUMERIC "no
 * burn found: ..." naming the peak seen and the threshold (no positive
 * peak, no time above the threshold, a total impulse that is not
 * positive), AD_ERR_NUMERIC when the impulse has no class.
 */
int curve_stats(const double *t_s, const double *f_n, size_t n, size_t min_run,
		struct curve_stats *st, struct ad_error *err);

/*
 * The statistics of a motor file's curve: from its implied (0, 0), the
 * plain first crossing, the whole curve's impulse. AD_ERR_RANGE when the
 * curve has no points or no thrust.
 */
int curve_stats_motor(const struct motor_curve *m, struct curve_stats *st,
		      struct ad_error *err);

/* The same, as the four numbers a .rse header states (motor_write_rse). */
int curve_motor_stats(const struct motor_curve *m, struct motor_stats *st,
		      struct ad_error *err);

/*
 * Whether a record was cut off: its first or last sample above the
 * threshold of st's window (the recording started or stopped during the
 * burn). Returns 1 and a sentence for the user in reason (what, the
 * thrust, its percentage of the peak, the time), 0 when complete.
 */
int curve_cut_off(const double *t_s, const double *f_n, size_t n,
		  const struct curve_stats *st, char *reason, size_t size);

/* ---- the exported curve --------------------------------------------- */

struct curve_export_opts {
	size_t max_points;	/* written points (the origin not counted); 0: CURVE_EXPORT_POINTS */
	double impulse_uncertainty_ns;	/* the reported standard uncertainty (0: unknown) */
	double noise_rms_n;	/* noise of the dense curve: no point is placed on it (0: unknown) */
};

struct curve_export_report {
	size_t points;			/* written (the origin not counted) */
	struct curve_stats st;		/* the exported curve's own numbers */
	double impulse_error_rel;	/* (exported - reported) / reported */
	double burn_time_error_rel;
	double max_deviation_n;		/* largest |export - dense| at the dense samples */
	size_t points_needed;		/* on refusal: fewest points meeting every rule, 0: none */
};

/*
 * The exported curve of a dense measured curve t_s/f_n (absolute times,
 * the compensated and corrected thrust) whose reported numbers are rep_st
 * (curve_stats of the same arrays): time 0 at rep_st->thrust_start_s, the
 * last point the zero at thrust_end_s (one sample step later when the
 * record ends in the burn). Points where the curve bends: a
 * Douglas-Peucker split on the vertical distance, never on a deviation
 * that the noise could make (sqrt(2 ln N) + 1 standard deviations of N
 * samples, from a chord between noisy ends), each point moved to the
 * bend nearby; values by a least-squares fit of
 * the piecewise-linear curve to every dense sample, constrained to the
 * reported total impulse, the peak point pinned to the reported peak,
 * rounded as a RASP file holds them. Rules (else AD_ERR_NUMERIC naming
 * the rule and the number of points that keeps it, in rep->points_needed):
 * the impulse within max(0.2 %, the stated uncertainty) of the reported,
 * the burn time within 1 %, the peak the reported peak, the impulse class
 * unchanged. out gets the points (malloc'd, t > 0, header fields empty);
 * rep (may be NULL) what the exported curve is. AD_ERR_ARG for
 * max_points < 3.
 */
int curve_export(const double *t_s, const double *f_n, size_t n,
		 const struct curve_stats *rep_st, const struct curve_export_opts *o,
		 struct motor_curve *out, struct curve_export_report *rep,
		 struct ad_error *err);

/* ---- the older reduction (cmd_thrust until it calls curve_export) ---- */

/*
 * Reduces a dense curve (t, f; n points, t[0] may be 0) to at most
 * max_points points: keeps the peak, ends at zero thrust, and chooses
 * points so that the reduced impulse is within rel_tol of the dense one.
 * Fills out->n/t_s/f_n (allocated).
 */
int curve_reduce(const double *t, const double *f, size_t n, size_t max_points,
		 double rel_tol, struct motor_curve *out, struct ad_error *err);

/*
 * The exported curve of a static test: the corrected thrust f (n samples
 * at t) strictly between start_s and end_s (the total-impulse region's
 * zero crossings, analysis/thrust.h), time from start_s, negative thrust
 * as 0, exact zeros at both ends, reduced by curve_reduce to max_points
 * within rel_tol. Fills out->n/t_s/f_n (allocated).
 */
int curve_export_reduce(const double *t, const double *f, size_t n, double start_s,
			double end_s, size_t max_points, double rel_tol, struct motor_curve *out,
			struct ad_error *err);

/*
 * motor_write_rse with the statistics of curve_motor_stats; _opts takes
 * the output's options (--force, the inputs it may not be: common/outfile.h).
 */
int curve_write_rse(const char *path, const struct motor_curve *m, struct ad_error *err);
int curve_write_rse_opts(const char *path, const struct motor_curve *m,
			 const struct ad_out_opts *opts, struct ad_error *err);

#endif
