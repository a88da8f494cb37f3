/*
 * curve.c - a thrust curve as the analysis sees it: the statistics a motor
 * file states about its own curve and the reduction of a dense measured
 * curve to the points of an export.
 */
#include "analysis/curve.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "analysis/thrust.h"

int curve_motor_stats(const struct motor_curve *m, struct motor_stats *st,
		      struct ad_error *err)
{
	double ign, bo, win, peak, peak_t, *tt, *ff;
	size_t i0 = (m->n > 0 && m->t_s[0] <= 0) ? 1 : 0, n;
	int rc;

	memset(st, 0, sizeof(*st));
	if (m->n <= i0)
		return ad_error_set(err, AD_ERR_RANGE, "the curve has no points");
	n = m->n - i0 + 1;
	tt = malloc(n * sizeof(double));
	ff = malloc(n * sizeof(double));
	if (!tt || !ff) {
		free(tt);
		free(ff);
		return ad_error_set(err, AD_ERR_NOMEM, "out of memory");
	}
	tt[0] = ff[0] = 0;	/* the implied origin of a motor file */
	memcpy(tt + 1, m->t_s + i0, (n - 1) * sizeof(double));
	memcpy(ff + 1, m->f_n + i0, (n - 1) * sizeof(double));
	rc = thrust_burn_window(tt, ff, n, THRUST_BURN_FRACTION, &ign, &bo, &win, &peak,
				&peak_t);
	free(tt);
	free(ff);
	if (rc)
		return ad_error_set(err, AD_ERR_RANGE, "the curve has no thrust");
	st->total_impulse_ns = motor_total_impulse(m);
	st->burn_time_s = bo - ign;
	st->average_thrust_n = bo > ign ? win / (bo - ign) : 0;
	st->peak_thrust_n = peak;
	return 0;
}

/* ---- curve reduction ---------------------------------------------------- */

/*
 * Reduction for export: a Douglas-Peucker split on the vertical distance
 * (thrust) from the chord. It starts from the origin, the peak and the
 * end point, and repeatedly adds the dense point farthest from the
 * reduced polyline until max_points are used or the polyline matches to
 * 0.01 % of the peak. The peak is kept by construction; the dense curve's
 * shape features (ignition spike, knee at burnout) are the points DP
 * picks first. The reduced impulse is then checked against rel_tol.
 */
int curve_reduce(const double *t, const double *f, size_t n,
		       size_t max_points, double rel_tol,
		       struct motor_curve *out, struct ad_error *err)
{
	double *tt = NULL, *ff = NULL, dense = 0, reduced = 0, peak = 0;
	unsigned char *keep = NULL;
	size_t m, ipk = 0, used, k;
	int rc = 0;

	motor_curve_init(out);
	if (n < 2 || max_points < 3)
		return ad_error_set(err, AD_ERR_ARG,
				    "curve reduction: need at least 2 points and --points >= 3 "
				    "(got %zu points, --points %zu)", n, max_points);
	/* working copy with the origin first and a zero last */
	m = n + 2;
	tt = malloc(m * sizeof(double));
	ff = malloc(m * sizeof(double));
	keep = calloc(m, 1);
	if (!tt || !ff || !keep) {
		rc = ad_error_set(err, AD_ERR_NOMEM, "out of memory");
		goto cleanup;
	}
	k = 0;
	if (t[0] > 0) {
		tt[k] = 0;
		ff[k++] = 0;
	} else if (t[0] < 0) {
		rc = ad_error_set(err, AD_ERR_ARG, "curve reduction: negative time %g s", t[0]);
		goto cleanup;
	}
	for (size_t i = 0; i < n; i++) {
		if (i > 0 && !(t[i] > t[i - 1])) {
			rc = ad_error_set(err, AD_ERR_ARG,
					  "curve reduction: times must strictly increase "
					  "(point %zu)", i + 1);
			goto cleanup;
		}
		tt[k] = t[i];
		ff[k++] = f[i] > 0 ? f[i] : 0;
	}
	if (k == 1 || ff[0] != 0) {
		/* t[0] == 0 with thrust: the origin is (0,0) by definition */
		ff[0] = 0;
	}
	if (ff[k - 1] != 0) {
		/* the record ends in thrust: close the curve one step later */
		tt[k] = tt[k - 1] + (tt[k - 1] - tt[k - 2]);
		ff[k] = 0;
		k++;
	}
	m = k;
	for (size_t i = 0; i < m; i++) {
		if (ff[i] > peak) {
			peak = ff[i];
			ipk = i;
		}
		if (i > 0)
			dense += 0.5 * (ff[i] + ff[i - 1]) * (tt[i] - tt[i - 1]);
	}
	if (!(peak > 0)) {
		rc = ad_error_set(err, AD_ERR_RANGE, "curve reduction: the curve has no thrust");
		goto cleanup;
	}
	keep[0] = keep[ipk] = keep[m - 1] = 1;
	used = 2;	/* written points: all kept but the origin */
	if (ipk == m - 1 || ipk == 0)
		used = 1;
	while (used < max_points) {
		double best = -1;
		size_t bi = 0, a = 0;
		for (size_t i = 1; i < m; i++) {
			if (!keep[i])
				continue;
			/* segment (a, i): farthest point from the chord */
			double dt = tt[i] - tt[a];
			for (size_t j = a + 1; j < i; j++) {
				double c = ff[a] + (ff[i] - ff[a]) * (tt[j] - tt[a]) / dt;
				double d = fabs(ff[j] - c);
				if (d > best) {
					best = d;
					bi = j;
				}
			}
			a = i;
		}
		if (best <= 1e-4 * peak)
			break;
		keep[bi] = 1;
		used++;
	}
	{
		size_t np = 0, a = 0;
		out->t_s = malloc(used * sizeof(double));
		out->f_n = malloc(used * sizeof(double));
		if (!out->t_s || !out->f_n) {
			rc = ad_error_set(err, AD_ERR_NOMEM, "out of memory");
			goto cleanup;
		}
		for (size_t i = 1; i < m; i++) {
			if (!keep[i])
				continue;
			out->t_s[np] = tt[i];
			out->f_n[np] = ff[i];
			reduced += 0.5 * (ff[i] + ff[a]) * (tt[i] - tt[a]);
			a = i;
			np++;
		}
		out->n = np;
	}
	if (fabs(reduced - dense) > rel_tol * dense) {
		rc = ad_error_set(err, AD_ERR_NUMERIC,
				  "curve reduction: %zu points give %.4g N s for %.4g N s "
				  "(%.2f %%, more than %.2f %%); allow more with --points",
				  out->n, reduced, dense, 100 * fabs(reduced - dense) / dense,
				  100 * rel_tol);
		goto cleanup;
	}
cleanup:
	free(tt);
	free(ff);
	free(keep);
	if (rc) {
		motor_curve_free(out);
		motor_curve_init(out);
	}
	return rc;
}

int curve_write_rse_opts(const char *path, const struct motor_curve *m,
			 const struct ad_out_opts *opts, struct ad_error *err)
{
	struct motor_stats st;

	/* A curve without thrust leaves st zero: the writer then names the
	 * header's problems first, else says the curve has no thrust. */
	if (curve_motor_stats(m, &st, NULL))
		memset(&st, 0, sizeof(st));
	return motor_write_rse_opts(path, m, &st, opts, err);
}

int curve_write_rse(const char *path, const struct motor_curve *m, struct ad_error *err)
{
	return curve_write_rse_opts(path, m, NULL, err);
}
