/*
 * curve.c - the definitions of a thrust curve's numbers, once: the 5 %
 * burn window, the total-impulse region, impulses, average and peak,
 * class and designation (docs/analysis.md; the rules of the certifying
 * bodies as ThrustCurve.org and OpenRocket apply them). The reduction to
 * an export is curve_export.c.
 */
#include "analysis/curve.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---- integration ----------------------------------------------------- */

/* Trapezoid area of segment (i-1, i) clipped to [a, b]. */
static double segment_area(const double *t, const double *f, size_t i, double a, double b)
{
	double t0 = t[i - 1], t1 = t[i];
	double lo = a > t0 ? a : t0, hi = b < t1 ? b : t1, s;

	if (hi <= lo)
		return 0.0;
	s = (f[i] - f[i - 1]) / (t1 - t0);
	return 0.5 * (2 * f[i - 1] + s * (lo - t0 + hi - t0)) * (hi - lo);
}

/* First index with t >= x (n if none). */
static size_t lower_index(const double *t, size_t n, double x)
{
	size_t lo = 0, hi = n;

	while (lo < hi) {
		size_t mid = lo + (hi - lo) / 2;
		if (t[mid] < x)
			lo = mid + 1;
		else
			hi = mid;
	}
	return lo;
}

double curve_integrate(const double *t_s, const double *f_n, size_t n, double a_s,
		       double b_s)
{
	double sum = 0;
	size_t i;

	if (n < 2 || !(b_s > a_s))
		return 0.0;
	i = lower_index(t_s, n, a_s);
	if (i == 0)
		i = 1;
	for (; i < n && t_s[i - 1] < b_s; i++)
		sum += segment_area(t_s, f_n, i, a_s, b_s);
	return sum;
}

int curve_impulse_fraction(const double *t_s, const double *f_n, size_t n, double start_s,
			   double end_s, double *phi)
{
	double tot = curve_integrate(t_s, f_n, n, start_s, end_s), cum = 0;

	if (!(tot > 0))
		return AD_ERR_NUMERIC;
	for (size_t i = 0; i < n; i++) {
		if (i > 0)
			cum += segment_area(t_s, f_n, i, start_s, end_s);
		phi[i] = t_s[i] <= start_s ? 0 : t_s[i] >= end_s ? 1 : cum / tot;
	}
	return 0;
}

/* ---- the burn window ------------------------------------------------- */

size_t curve_guard_run(double rate_hz, int motor_file)
{
	return motor_file || !(rate_hz >= CURVE_DENSE_RATE_HZ) ? 1 : CURVE_GUARD_RUN;
}

/* Time where the segment (i-1, i) crosses level (linear interpolation). */
static double cross_time(const double *t, const double *f, size_t i, double level)
{
	double df = f[i] - f[i - 1];

	if (df == 0)
		return t[i];
	return t[i - 1] + (level - f[i - 1]) / df * (t[i] - t[i - 1]);
}

/* True when f[i .. i+run-1] are all above thr (run clipped at n). */
static int run_above(const double *f, size_t n, size_t i, size_t run, double thr)
{
	for (size_t k = i; k < i + run && k < n; k++)
		if (!(f[k] > thr))
			return 0;
	return 1;
}

int curve_burn_window(const double *t_s, const double *f_n, size_t n, double fraction,
		      size_t min_run, struct curve_window *w, struct ad_error *err)
{
	size_t ipk = 0, i, j;
	double thr;

	memset(w, 0, sizeof(*w));
	if (n < 2)
		return ad_error_set(err, AD_ERR_NUMERIC,
				    "no burn found: %zu sample%s, a curve needs two", n,
				    n == 1 ? "" : "s");
	for (i = 1; i < n; i++)
		if (f_n[i] > f_n[ipk])
			ipk = i;
	w->peak_n = f_n[ipk];
	w->peak_time_s = t_s[ipk];
	w->peak_index = ipk;
	if (!(w->peak_n > 0))
		return ad_error_set(err, AD_ERR_NUMERIC,
				    "no burn found: the thrust never rises above zero (its "
				    "largest value is %.6g N)", w->peak_n);
	thr = w->threshold_n = fraction * w->peak_n;
	if (min_run < 1)
		min_run = 1;
	/* first rise above the threshold (the peak's own run always qualifies) */
	for (i = 0; i < ipk && !(f_n[i] > thr && run_above(f_n, n, i, min_run, thr)); i++)
		;
	while (i == ipk && i > 0 && f_n[i - 1] > thr)
		i--;	/* the peak's own run, shorter than min_run: its start */
	w->starts_in_burn = i == 0;
	w->ignition_s = i == 0 ? t_s[0] : cross_time(t_s, f_n, i, thr);
	/* last fall below it */
	for (j = n - 1; j > ipk &&
	     !(f_n[j] > thr && run_above(f_n, n, j + 1 >= min_run ? j + 1 - min_run : 0,
					 min_run, thr));
	     j--)
		;
	if (j == ipk)
		while (j + 1 < n && f_n[j + 1] > thr)
			j++;
	w->ends_in_burn = j == n - 1;
	w->burnout_s = j == n - 1 ? t_s[n - 1] : cross_time(t_s, f_n, j + 1, thr);
	w->burn_time_s = w->burnout_s - w->ignition_s;
	w->window_impulse_ns = curve_integrate(t_s, f_n, n, w->ignition_s, w->burnout_s);
	return 0;
}

void curve_thrust_region(const double *t_s, const double *f_n, size_t n,
			 double ignition_s, double burnout_s, double *start_s, double *end_s)
{
	size_t i = lower_index(t_s, n, ignition_s), j = lower_index(t_s, n, burnout_s);

	if (i >= n)
		i = n - 1;
	while (i > 0 && f_n[i - 1] > 0)
		i--;
	*start_s = i == 0 ? t_s[0] : cross_time(t_s, f_n, i, 0.0);
	if (*start_s > ignition_s)
		*start_s = ignition_s;
	while (j < n && f_n[j] > 0)
		j++;
	*end_s = j >= n ? t_s[n - 1] : cross_time(t_s, f_n, j, 0.0);
	if (*end_s < burnout_s)
		*end_s = burnout_s;
}

/* ---- class and designation -------------------------------------------- */

int curve_impulse_class(double impulse_ns, char *buf, size_t size, double *lower,
			double *upper)
{
	/* NAR Sporting Code: A is (1.25, 2.5] N s, each letter doubles; the
	 * fractional A classes halve downwards from 1.25. */
	static const double a_lower = 1.25;
	double lo, hi;

	if (!(impulse_ns > 0) || !isfinite(impulse_ns)) {
		if (size)
			buf[0] = '\0';
		return AD_ERR_RANGE;
	}
	if (impulse_ns <= a_lower / 4) {
		snprintf(buf, size, "1/8A");
		lo = 0;
		hi = a_lower / 4;
	} else if (impulse_ns <= a_lower / 2) {
		snprintf(buf, size, "1/4A");
		lo = a_lower / 4;
		hi = a_lower / 2;
	} else if (impulse_ns <= a_lower) {
		snprintf(buf, size, "1/2A");
		lo = a_lower / 2;
		hi = a_lower;
	} else {
		/* index = ceil(log2(I / 1.25)), corrected against exact powers of
		 * two so that a boundary value lands in the lower class (upper
		 * bound inclusive), whatever log2's rounding. */
		int idx = (int)ceil(log2(impulse_ns / a_lower));
		if (idx < 1)
			idx = 1;
		while (ldexp(a_lower, idx) < impulse_ns)
			idx++;
		while (idx > 1 && ldexp(a_lower, idx - 1) >= impulse_ns)
			idx--;
		if (idx > 26) {
			if (size)
				buf[0] = '\0';
			return AD_ERR_RANGE;
		}
		snprintf(buf, size, "%c", 'A' + idx - 1);
		lo = ldexp(a_lower, idx - 1);
		hi = ldexp(a_lower, idx);
	}
	if (lower)
		*lower = lo;
	if (upper)
		*upper = hi;
	return 0;
}

void curve_designation(const char *klass, double average_thrust_n, double delay_s,
		       char *buf, size_t size)
{
	/* Average thrust rounded half away from zero (64.5 N -> 65). */
	long avg = lround(average_thrust_n);

	if (delay_s == CURVE_DELAY_PLUGGED)
		snprintf(buf, size, "%s%ld-P", klass, avg);
	else if (delay_s >= 0)
		snprintf(buf, size, "%s%ld-%ld", klass, avg, lround(delay_s));
	else
		snprintf(buf, size, "%s%ld", klass, avg);
}

/* ---- statistics -------------------------------------------------------- */

/* The numbers that follow from the window and the total impulse. */
static int stats_finish(struct curve_stats *st, struct ad_error *err)
{
	double lo = 0, hi = 0;

	if (!(st->total_impulse_ns > 0))
		return ad_error_set(err, AD_ERR_NUMERIC,
				    "no burn found: the total impulse is %.6g N s (peak %.6g N, "
				    "threshold %.6g N)", st->total_impulse_ns, st->w.peak_n,
				    st->w.threshold_n);
	st->burn_time_s = st->w.burn_time_s;
	st->peak_thrust_n = st->w.peak_n;
	st->average_thrust_n = st->w.window_impulse_ns / st->w.burn_time_s;
	if (curve_impulse_class(st->total_impulse_ns, st->impulse_class,
				sizeof(st->impulse_class), &lo, &hi) != 0)
		return ad_error_set(err, AD_ERR_NUMERIC,
				    "total impulse %.6g N s has no impulse class",
				    st->total_impulse_ns);
	st->class_lower_ns = lo;
	st->class_upper_ns = hi;
	st->percent_of_class = 100.0 * (st->total_impulse_ns - lo) / (hi - lo);
	return 0;
}

int curve_stats(const double *t_s, const double *f_n, size_t n, size_t min_run,
		struct curve_stats *st, struct ad_error *err)
{
	int rc;

	memset(st, 0, sizeof(*st));
	rc = curve_burn_window(t_s, f_n, n, CURVE_BURN_FRACTION, min_run, &st->w, err);
	if (rc)
		return rc;
	if (!(st->w.burn_time_s > 0))
		return ad_error_set(err, AD_ERR_NUMERIC,
				    "no burn found: the thrust is above the %.6g N threshold "
				    "(5 %% of the %.6g N peak) for no measurable time (a single "
				    "spike?)", st->w.threshold_n, st->w.peak_n);
	curve_thrust_region(t_s, f_n, n, st->w.ignition_s, st->w.burnout_s,
			    &st->thrust_start_s, &st->thrust_end_s);
	st->total_impulse_ns = curve_integrate(t_s, f_n, n, st->thrust_start_s,
					       st->thrust_end_s);
	return stats_finish(st, err);
}

int curve_stats_motor(const struct motor_curve *m, struct curve_stats *st,
		      struct ad_error *err)
{
	size_t i0 = (m->n > 0 && m->t_s[0] <= 0) ? 1 : 0, n;
	double *tt, *ff;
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
	rc = curve_burn_window(tt, ff, n, CURVE_BURN_FRACTION, 1, &st->w, NULL);
	free(tt);
	free(ff);
	if (rc || !(st->w.burn_time_s > 0))
		return ad_error_set(err, AD_ERR_RANGE, "the curve has no thrust");
	/* a motor file's total impulse is its whole curve */
	st->thrust_start_s = 0;
	st->thrust_end_s = m->t_s[m->n - 1];
	st->total_impulse_ns = motor_total_impulse(m);
	rc = stats_finish(st, NULL);
	if (rc && st->total_impulse_ns > 0)
		return ad_error_set(err, rc, "total impulse %.6g N s has no impulse class",
				    st->total_impulse_ns);
	return rc ? ad_error_set(err, AD_ERR_RANGE, "the curve has no thrust") : 0;
}

int curve_motor_stats(const struct motor_curve *m, struct motor_stats *ms,
		      struct ad_error *err)
{
	struct curve_stats st;
	int rc = curve_stats_motor(m, &st, err);

	memset(ms, 0, sizeof(*ms));
	/* a curve too large for a class still has its four numbers */
	if (rc && !(st.w.burn_time_s > 0 && st.total_impulse_ns > 0))
		return rc;
	ms->total_impulse_ns = st.total_impulse_ns;
	ms->burn_time_s = st.w.burn_time_s;
	ms->average_thrust_n = st.w.window_impulse_ns / st.w.burn_time_s;
	ms->peak_thrust_n = st.w.peak_n;
	return 0;
}

int curve_cut_off(const double *t_s, const double *f_n, size_t n,
		  const struct curve_stats *st, char *reason, size_t size)
{
	int len = 0;

	if (size)
		reason[0] = '\0';
	if (n == 0 || !(st->w.peak_n > 0))
		return 0;
	if (st->w.starts_in_burn)
		len = snprintf(reason, size,
			       "the record starts during the burn: %.4g N (%.0f %% of the "
			       "%.4g N peak) at its first sample, %.4f s", f_n[0],
			       100 * f_n[0] / st->w.peak_n, st->w.peak_n, t_s[0]);
	if (st->w.ends_in_burn && (len < 0 || (size_t)len < size))
		snprintf(reason + (len > 0 ? len : 0), size - (size_t)(len > 0 ? len : 0),
			 "%sthe record ends during the burn: %.4g N (%.0f %% of the %.4g N "
			 "peak, above the 5 %% threshold) at its last sample, %.4f s",
			 len > 0 ? "; " : "", f_n[n - 1], 100 * f_n[n - 1] / st->w.peak_n,
			 st->w.peak_n, t_s[n - 1]);
	return st->w.starts_in_burn || st->w.ends_in_burn;
}
