/*
 * oscill_record.c - what comes before and beside the decay analysis of
 * a balance record (oscill.h): finding the releases, the wind-off
 * coast-down of the pivot's friction, the clipped-sensor check.
 */
#include "analysis/oscill.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "analysis/oscill_fit.h"
#include "common/util.h"

/* Clipping: a flat run at the record extreme longer than this fraction of a period. */
#define CLIP_PERIOD_FRACTION 0.08

/* ---- releases ----------------------------------------------------------- */

/* Noise from the median |second difference| (1.4826 MAD, var(d2) = 6 sigma^2). */
static double noise_sigma(const double *x, size_t n)
{
	size_t step = n > 40000 ? n / 20000 : 1, m = 0;
	double *d = malloc((n / step + 2) * sizeof(*d)), s;

	if (!d || n < 3) {
		free(d);
		return 0;
	}
	for (size_t i = 1; i + 1 < n; i += step)
		d[m++] = fabs(x[i + 1] - 2 * x[i] + x[i - 1]);
	qsort(d, m, sizeof(*d), oscill_cmp_double);
	s = 1.4826 * d[m / 2] / sqrt(6.0);
	free(d);
	return s;
}

struct still_run {
	size_t start, end;	/* [start, end) */
	double level;
};

/* Appends the still run [start, end) with its mean level, growing the array. */
static int add_run(const double *x, size_t start, size_t end, struct still_run **runs,
		   size_t *nr, size_t *cap)
{
	double s = 0;

	if (*nr == *cap) {
		struct still_run *nrn = realloc(*runs, 2 * *cap * sizeof(**runs));
		if (!nrn)
			return -1;
		*runs = nrn;
		*cap *= 2;
	}
	for (size_t k = start; k < end; k++)
		s += x[k];
	(*runs)[*nr].start = start;
	(*runs)[*nr].end = end;
	(*runs)[*nr].level = s / (double)(end - start);
	(*nr)++;
	return 0;
}

/*
 * The still stretches: maximal runs of windows [i, i+W) whose spread is
 * within tol, found with a sliding min and max (monotonic deques).
 * *runs is malloc'd.
 */
static int find_still_runs(const double *x, size_t n, size_t W, double tol,
			   struct still_run **runs, size_t *nr, struct ad_error *err)
{
	size_t hmax = 0, tmax = 0, hmin = 0, tmin = 0, run_start = 0, cap = 16;
	size_t *dqmax = malloc(n * sizeof(*dqmax)), *dqmin = malloc(n * sizeof(*dqmin));
	int in_run = 0, rc = 0;

	*nr = 0;
	*runs = malloc(cap * sizeof(**runs));
	if (!*runs || !dqmax || !dqmin) {
		rc = ad_error_set(err, AD_ERR_NOMEM, "out of memory");
		goto out;
	}
	for (size_t j = 0; j < n; j++) {
		while (tmax > hmax && x[dqmax[tmax - 1]] <= x[j])
			tmax--;
		dqmax[tmax++] = j;
		while (tmin > hmin && x[dqmin[tmin - 1]] >= x[j])
			tmin--;
		dqmin[tmin++] = j;
		if (j + 1 < W)
			continue;
		size_t i = j + 1 - W;	/* window [i, j] */
		while (dqmax[hmax] < i)
			hmax++;
		while (dqmin[hmin] < i)
			hmin++;
		int still = x[dqmax[hmax]] - x[dqmin[hmin]] <= tol;
		if (still && !in_run) {
			in_run = 1;
			run_start = i;
		}
		if ((!still || j + 1 == n) && in_run) {
			size_t end = still ? n : j;	/* last still window ended at j-1 */
			in_run = 0;
			if (add_run(x, run_start, end, runs, nr, &cap) < 0) {
				rc = ad_error_set(err, AD_ERR_NOMEM, "out of memory");
				goto out;
			}
		}
	}
out:
	free(dqmax);
	free(dqmin);
	return rc;
}

/* The rest angle: median level of the still stretches within thr of zero (0 if none). */
static int rest_angle(const struct still_run *runs, size_t nr, double thr, double *rest,
		      struct ad_error *err)
{
	double *lv = malloc((nr + 1) * sizeof(*lv));
	size_t m = 0;

	*rest = 0;
	if (!lv)
		return ad_error_set(err, AD_ERR_NOMEM, "out of memory");
	for (size_t k = 0; k < nr; k++)
		if (fabs(runs[k].level) < thr)
			lv[m++] = runs[k].level;
	if (m) {
		qsort(lv, m, sizeof(*lv), oscill_cmp_double);
		*rest = lv[m / 2];
	}
	free(lv);
	return 0;
}

/*
 * Where the decay from the release at sample i ends, at most at end: cut
 * where a half cycle (between crossings of the rest angle, with
 * hysteresis tol) is clearly larger than the one before, which is the
 * operator taking hold of the model again; hold_amp is the held
 * excursion.
 */
static size_t decay_end(const double *x, size_t i, size_t end, double rest, double tol,
			double hold_amp)
{
	size_t last_cross = i, j;
	double prev_amp = 0, amp = 0;
	int sign = 0, half = 0;

	for (j = i; j < end; j++) {
		double d = x[j] - rest;
		int s = d > tol ? 1 : d < -tol ? -1 : sign;
		if (s != sign && sign != 0) {
			if (half >= 2 && amp > 1.2 * prev_amp && amp > 3 * tol)
				break;
			prev_amp = half ? amp : hold_amp;
			amp = 0;
			half++;
			last_cross = j;
		}
		sign = s;
		if (fabs(d) > amp)
			amp = fabs(d);
	}
	/* the half cycle that grew (also the last one, a ramp into the next hold) */
	if (half >= 2 && amp > 1.2 * prev_amp && amp > 3 * tol)
		end = last_cross;
	return end;
}

int oscill_find_releases(const double *x, size_t n, double rate_hz,
			 const struct oscill_release_opts *opts, struct oscill_release **out,
			 size_t *n_out, struct ad_error *err)
{
	double thr = opts && opts->threshold_rad > 0 ? opts->threshold_rad : 3.0 * AD_PI / 180.0;
	double hold_s = opts && opts->min_hold_s > 0 ? opts->min_hold_s : 0.3;
	size_t W = (size_t)(hold_s * rate_hz), nr = 0, nrel = 0;
	struct still_run *runs = NULL;
	struct oscill_release *rel = NULL;
	double sigma, tol, rest = 0;
	int rc = 0;

	*out = NULL;
	*n_out = 0;
	if (W < 4)
		W = 4;
	if (n < 2 * W)
		return 0;
	sigma = noise_sigma(x, n);
	tol = 8.0 * sigma;
	if (tol < 0.02 * thr)
		tol = 0.02 * thr;
	if ((rc = find_still_runs(x, n, W, tol, &runs, &nr, err)) < 0 ||
	    (rc = rest_angle(runs, nr, thr, &rest, err)) < 0)
		goto out;
	rel = calloc(nr + 1, sizeof(*rel));
	if (!rel) {
		rc = ad_error_set(err, AD_ERR_NOMEM, "out of memory");
		goto out;
	}
	for (size_t k = 0; k < nr; k++) {
		struct oscill_release *r;
		size_t end, i;

		if (fabs(runs[k].level - rest) < thr || runs[k].end >= n)
			continue;
		/* the release: the last sample still within tol of the hold level */
		i = runs[k].end;
		while (i + 1 < n && fabs(x[i] - runs[k].level) <= tol)
			i++;
		i = i > runs[k].end ? i - 1 : runs[k].end - 1;
		end = k + 1 < nr ? runs[k + 1].start : n;
		if (end <= i + 1)
			continue;	/* no motion between this still stretch and the next */
		end = decay_end(x, i, end, rest, tol, fabs(runs[k].level - rest));
		if (end <= i + 1)
			continue;
		r = &rel[nrel++];
		r->hold_start = runs[k].start;
		r->release = i;
		r->end = end;
		r->hold_angle_rad = runs[k].level;
		r->rest_angle_rad = k + 1 < nr && fabs(runs[k + 1].level - rest) < thr ? runs[k + 1].level
											 : NAN;
	}
	*out = rel;
	*n_out = nrel;
	rel = NULL;
out:
	free(rel);
	free(runs);
	return rc;
}

int oscill_coast_down(const double *x, size_t n, double rate_hz, struct oscill_coast *out,
		      struct ad_error *err)
{
	size_t h = (size_t)lround(0.05 * rate_hz), m = 0, cap;
	double *w = NULL, *acc = NULL, sgn = 0, a, b, se_b, se_a;
	int rc = 0;

	memset(out, 0, sizeof(*out));
	if (h < 3)
		h = 3;
	if (n < 10 * h)
		return ad_error_set(err, AD_ERR_NUMERIC,
				    "coast-down: %zu samples, need at least %zu (1 s)", n, 10 * h);
	cap = n / h + 1;
	w = malloc(cap * sizeof(*w));
	acc = malloc(cap * sizeof(*acc));
	if (!w || !acc) {
		rc = ad_error_set(err, AD_ERR_NOMEM, "out of memory");
		goto out;
	}
	for (size_t c = h; c + h < n; c += h) {
		/* x = a0 + a1 u + a2 u^2 over u = -h..h samples (symmetric), u in seconds */
		struct oscill_quad_sums q = oscill_quad_sums(x, c, h, 1.0 / rate_hz, x[c]);
		double a1 = q.sux / q.s2, a2 = (q.s0 * q.su2x - q.s2 * q.sx) / (q.s0 * q.s4 - q.s2 * q.s2);
		if (m == 0) {
			sgn = a1 >= 0 ? 1 : -1;
			out->initial_rate_rad_s = fabs(a1);
		}
		if (sgn * a1 < 0.05 * out->initial_rate_rad_s)
			break;	/* (nearly) stopped: dry friction holds it from here */
		w[m] = sgn * a1;
		acc[m] = sgn * 2.0 * a2;
		m++;
	}
	if (!(out->initial_rate_rad_s > 0) || m < 5) {
		rc = ad_error_set(err, AD_ERR_NUMERIC,
				  "coast-down: the model does not spin down over at least 5 windows "
				  "of %.3g s (initial rate %.3g deg/s)",
				  2.0 * (double)h / rate_hz, out->initial_rate_rad_s * 180.0 / AD_PI);
		goto out;
	}
	/* dW/dt = -a W - b */
	if (oscill_linfit(w, acc, NULL, m, &b, &a, &se_a, &se_b, NULL) < 0) {
		rc = ad_error_set(err, AD_ERR_NUMERIC, "coast-down: the rate does not vary");
		goto out;
	}
	out->viscous_per_s = -a;
	out->viscous_stderr_per_s = se_a;
	out->coulomb_rad_per_s2 = -b;
	out->coulomb_stderr_rad_per_s2 = se_b;
	out->n_windows = m;
	if (out->viscous_per_s < -3 * se_a || out->coulomb_rad_per_s2 < -3 * se_b)
		rc = ad_error_set(err, AD_ERR_NUMERIC,
				  "coast-down: the rate decay is not friction (viscous %.3g 1/s, "
				  "Coulomb %.3g rad/s^2): is this a spin-down record?",
				  out->viscous_per_s, out->coulomb_rad_per_s2);
out:
	free(w);
	free(acc);
	return rc;
}

int oscill_check_clipping(const double *x, size_t n, double rate_hz, double freq_hz,
			  double record_min, double record_max, struct ad_error *err)
{
	size_t lim = (size_t)(CLIP_PERIOD_FRACTION * rate_hz / freq_hz), run = 0;

	if (lim < 3)
		lim = 3;
	for (size_t i = 0; i < n; i++) {
		if (x[i] == record_max || x[i] == record_min) {
			if (++run > lim)
				return ad_error_set(err, AD_ERR_RANGE,
						    "the angle sits flat at the record's extreme for %zu samples, "
						    "%.3f s after the release: clipped sensor",
						    run, (double)i / rate_hz);
		} else {
			run = 0;
		}
	}
	return 0;
}
