/*
 * curve.h - a thrust curve as the analysis sees it (the burn window of
 * analysis/thrust.h applied to a motor file's curve, common/format/motor.h).
 */
#ifndef AN_CURVE_H
#define AN_CURVE_H

#include <stddef.h>

#include "common/err.h"
#include "common/format/motor.h"

/*
 * The statistics of a motor file's curve (from its implied origin): total
 * impulse, burn time and average thrust in the 5 %-of-peak window, peak.
 * AD_ERR_RANGE when the curve has no thrust.
 */
int curve_motor_stats(const struct motor_curve *m, struct motor_stats *st,
		      struct ad_error *err);

/*
 * Reduces a dense curve (t, f; n points, t[0] may be 0) to at most
 * max_points points for export: keeps the peak, ends at zero thrust, and
 * chooses points so that the reduced impulse is within rel_tol (0.005)
 * of the dense one. Fills out->n/t_s/f_n (allocated).
 */
int curve_reduce(const double *t, const double *f, size_t n, size_t max_points,
		 double rel_tol, struct motor_curve *out, struct ad_error *err);

/*
 * motor_write_rse with the statistics of curve_motor_stats; _opts takes
 * the output's options (--force, the inputs it may not be: common/outfile.h).
 */
int curve_write_rse(const char *path, const struct motor_curve *m, struct ad_error *err);
int curve_write_rse_opts(const char *path, const struct motor_curve *m,
			 const struct ad_out_opts *opts, struct ad_error *err);

#endif
