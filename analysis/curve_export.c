/*
 * curve_export.c - a dense measured curve reduced to the points of an
 * export (.eng, .rse, the stored curve): curve_export(), and the older
 * curve_reduce() that cmd_thrust calls until it moves to curve_export.
 */
#include "analysis/curve.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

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

/* ---- curve_export ------------------------------------------------------ */

/* A point is never placed on a deviation that noise could make: the
 * largest of N Gaussian samples is about sqrt(2 ln N) standard
 * deviations; one more keeps the chance of a noise point below 0.1 %
 * (the deviation is from a chord between two noisy samples: sqrt 2 of
 * the smoothed curve's noise). */
#define EXPORT_NOISE_MARGIN 1.0
/* ... nor below this fraction of the peak (a noise-free curve). */
#define EXPORT_MIN_DEV_REL 1e-4
/* The fewest points that keep every rule are searched this far. */
#define EXPORT_SEARCH_EXTRA 256
/* Bound iterations of the least-squares fit (values clamped to 0..peak). */
#define EXPORT_FIT_PASSES 8

/* Points are chosen on the curve smoothed by a moving average over this
 * time (centred; none on a record sparser than two samples in it): the
 * noise of a chord's end points would otherwise decide where the next
 * point goes. */
#define EXPORT_SMOOTH_S 1e-3
/* On a noisy curve a point chosen by the split moves to the bend within
 * this time around it, at least 3 samples beyond the smoothing's
 * half-width (snap_bend). */
#define EXPORT_SNAP_S 10e-3
#define EXPORT_SNAP_MIN 3

/* The working curve: the origin, the dense samples of the region, the
 * closing zero; times from the export's origin. s is f smoothed for the
 * choice of points, over 2 h + 1 samples. */
struct work {
	double *t, *f, *s;
	size_t m, ipk, h;
	double peak;
};

static int work_build(const double *t, const double *f, size_t n,
		      const struct curve_stats *st, struct work *w, struct ad_error *err)
{
	double origin = st->thrust_start_s, end = st->thrust_end_s;
	double dt0 = t[1] - t[0], dt1 = t[n - 1] - t[n - 2];
	size_t k = 0;

	w->t = malloc((n + 3) * sizeof(double));
	w->f = malloc((n + 3) * sizeof(double));
	w->s = malloc((n + 3) * sizeof(double));
	if (!w->t || !w->f || !w->s)
		return ad_error_set(err, AD_ERR_NOMEM, "out of memory");
	/* a record that starts (ends) during the burn: the origin (closing
	 * zero) one sample step before (after) it */
	if (origin <= t[0] && f[0] > 0)
		origin = t[0] - dt0;
	w->t[k] = 0;
	w->f[k++] = 0;
	for (size_t i = 0; i < n; i++)
		if (t[i] > origin && (t[i] < end || (t[i] == end && f[i] > 0))) {
			w->t[k] = t[i] - origin;
			w->f[k++] = f[i] > 0 ? f[i] : 0;
		}
	w->t[k] = w->t[k - 1] < end - origin ? end - origin : w->t[k - 1] + dt1;
	w->f[k++] = 0;
	w->m = k;
	w->ipk = 0;
	for (size_t i = 1; i < k; i++)
		if (w->f[i] > w->f[w->ipk])
			w->ipk = i;
	w->peak = w->f[w->ipk];
	if (k < 3 || !(w->peak > 0))
		return ad_error_set(err, AD_ERR_NUMERIC, "no burn found: nothing to export in "
				    "%.6g .. %.6g s", st->thrust_start_s, end);
	/* the moving average (prefix sums), symmetric and so shorter near the
	 * ends (a symmetric average leaves a straight segment straight) */
	w->h = (size_t)floor(0.5 * EXPORT_SMOOTH_S * (double)(k - 1) / w->t[k - 1]);
	{
		double *cum = malloc((k + 1) * sizeof(double));
		if (!cum)
			return ad_error_set(err, AD_ERR_NOMEM, "out of memory");
		cum[0] = 0;
		for (size_t i = 0; i < k; i++)
			cum[i + 1] = cum[i] + w->f[i];
		for (size_t i = 0; i < k; i++) {
			size_t hw = w->h < i ? w->h : i;
			hw = hw < k - 1 - i ? hw : k - 1 - i;
			w->s[i] = (cum[i + hw + 1] - cum[i - hw]) / (double)(2 * hw + 1);
		}
		free(cum);
	}
	return 0;
}

/* Sum of squares of s minus the chord from sample a to sample b over a..b. */
static double chord_sse(const struct work *w, size_t a, size_t b)
{
	double m = (w->s[b] - w->s[a]) / (w->t[b] - w->t[a]), sum = 0;

	for (size_t i = a + 1; i < b; i++) {
		double r = w->s[i] - w->s[a] - m * (w->t[i] - w->t[a]);
		sum += r * r;
	}
	return sum;
}

/*
 * The bend near the point j that the split chose inside (a, b): the
 * farthest point from a chord is the bend exactly on a polyline, but on
 * a noisy curve it can land a sample or two beside a steep bend (along
 * the shallow side the distance changes slowly), and the chord to it
 * then misses the bend by the steep slope times the offset, which costs
 * another point. So the point moves, within EXPORT_SNAP_S, to where two
 * chords over twice that on each side fit the smoothed curve best: the
 * bend itself, where both chords lie on the curve.
 */
static size_t snap_bend(const struct work *w, size_t a, size_t b, size_t j)
{
	size_t r = (size_t)(EXPORT_SNAP_S * (double)(w->m - 1) / w->t[w->m - 1]);
	size_t lo, hi, best_j = j, wa, wb;
	double best;

	if (r < w->h + EXPORT_SNAP_MIN)
		r = w->h + EXPORT_SNAP_MIN;
	lo = j > a + r ? j - r : a + 1;
	hi = j + r < b ? j + r : b - 1;
	wa = j > a + 2 * r ? j - 2 * r : a;
	wb = j + 2 * r < b ? j + 2 * r : b;
	best = chord_sse(w, wa, j) + chord_sse(w, j, wb);

	for (size_t k = lo; k <= hi; k++) {
		double e;
		if (k <= wa || k >= wb)
			continue;
		e = chord_sse(w, wa, k) + chord_sse(w, k, wb);
		if (e < best) {
			best = e;
			best_j = k;
		}
	}
	return best_j;
}

struct seg {
	size_t a, b, far;
	double d;	/* vertical distance of far from the chord a-b */
};

static void seg_far(const struct work *w, struct seg *s)
{
	double dt = w->t[s->b] - w->t[s->a];
	const double *y = w->s;

	s->d = -1;
	s->far = s->a;
	for (size_t j = s->a + 1; j < s->b; j++) {
		double c = y[s->a] + (y[s->b] - y[s->a]) * (w->t[j] - w->t[s->a]) / dt;
		double d = fabs(y[j] - c);
		if (d > s->d) {
			s->d = d;
			s->far = j;
		}
	}
}

/*
 * The order in which points join the export: the peak, the closing zero,
 * then Douglas-Peucker's farthest point of the worst segment of the
 * smoothed curve, while its distance exceeds tol (Douglas & Peucker,
 * Canadian Cartographer 10(2), 1973, on the vertical distance), moved to
 * the bend nearby on a noisy curve (snap_bend). The first K of order are
 * the K most significant bends; the curve's features come before its
 * noise. (Adding instead the point farthest from the least-squares fit
 * was tried: on polylines it lands beside the corners and needs more
 * points for the same departure.)
 */
static int dp_order(const struct work *w, size_t kmax, double tol, int noisy, size_t *order,
		    size_t *n_order)
{
	struct seg *sg = malloc((kmax + 2) * sizeof(*sg));
	size_t ns = 0, no = 0;

	if (!sg)
		return AD_ERR_NOMEM;
	order[no++] = w->ipk;
	order[no++] = w->m - 1;
	sg[ns++] = (struct seg){ 0, w->ipk, 0, 0 };
	sg[ns++] = (struct seg){ w->ipk, w->m - 1, 0, 0 };
	seg_far(w, &sg[0]);
	seg_far(w, &sg[1]);
	while (no < kmax) {
		size_t best = 0;
		for (size_t i = 1; i < ns; i++)
			if (sg[i].d > sg[best].d)
				best = i;
		if (!(sg[best].d > tol))
			break;
		if (noisy)
			sg[best].far = snap_bend(w, sg[best].a, sg[best].b, sg[best].far);
		order[no++] = sg[best].far;
		sg[ns] = (struct seg){ sg[best].far, sg[best].b, 0, 0 };
		sg[best].b = sg[best].far;
		seg_far(w, &sg[best]);
		seg_far(w, &sg[ns]);
		ns++;
	}
	*n_order = no;
	free(sg);
	return 0;
}

/* Solves the symmetric tridiagonal equations, d diagonal, o[i] = A[i][i+1],
 * by Thomas' algorithm (no pivoting: the system is positive definite). */
static void tri_solve(const double *d, const double *o, const double *r, size_t n, double *x,
		      double *cp)
{
	double den = d[0];

	cp[0] = n > 1 ? o[0] / den : 0;
	x[0] = r[0] / den;
	for (size_t i = 1; i < n; i++) {
		den = d[i] - o[i - 1] * cp[i - 1];
		cp[i] = i + 1 < n ? o[i] / den : 0;
		x[i] = (r[i] - o[i - 1] * x[i - 1]) / den;
	}
	for (size_t i = n - 1; i-- > 0;)
		x[i] -= cp[i] * x[i + 1];
}

/* The least-squares system of the piecewise-linear curve through knots
 * tau[0..nk) fitted to every working sample, each weighted by its share
 * of the time axis (the discrete L2 norm of the difference). */
static void fit_system(const struct work *w, const double *y, const double *tau, size_t nk,
		       double *d, double *o, double *r)
{
	size_t k = 0;

	memset(d, 0, nk * sizeof(double));
	memset(o, 0, nk * sizeof(double));
	memset(r, 0, nk * sizeof(double));
	for (size_t j = 0; j < w->m; j++) {
		double tj = w->t[j] < tau[nk - 1] ? w->t[j] : tau[nk - 1], lam, a, b;
		double wt = 0.5 * ((j + 1 < w->m ? w->t[j + 1] : w->t[j]) -
				   (j > 0 ? w->t[j - 1] : w->t[j]));
		while (k + 2 < nk && tj > tau[k + 1])
			k++;
		lam = (tj - tau[k]) / (tau[k + 1] - tau[k]);
		lam = lam < 0 ? 0 : lam > 1 ? 1 : lam;
		a = 1 - lam;
		b = lam;
		d[k] += wt * a * a;
		d[k + 1] += wt * b * b;
		o[k] += wt * a * b;
		r[k] += wt * a * y[j];
		r[k + 1] += wt * b * y[j];
	}
}

/*
 * Knot values: least squares to the samples y with the total impulse
 * sum_k v_k (tau_{k+1} - tau_{k-1}) / 2 = target (a Lagrange multiplier:
 * v = u + mu w with A u = r, A w = c), v fixed at 0 at both ends and at
 * the peak at knot kp; values that leave 0 .. peak are fixed at the bound
 * and the fit repeated. v has nk values.
 */
static int fit_values(const struct work *w, const double *y, const double *tau, size_t nk,
		      size_t kp, double target, double *v)
{
	double *buf = malloc(10 * nk * sizeof(double));
	double *d0, *o0, *r0, *d, *o, *r, *c, *u, *x, *sc;
	unsigned char *fixed = calloc(nk, 1);
	int rc = 0;

	if (!buf || !fixed) {
		rc = AD_ERR_NOMEM;
		goto out;
	}
	d0 = buf, o0 = d0 + nk, r0 = o0 + nk, d = r0 + nk, o = d + nk, r = o + nk;
	c = r + nk, u = c + nk, x = u + nk, sc = x + nk;
	fit_system(w, y, tau, nk, d0, o0, r0);
	memset(v, 0, nk * sizeof(double));
	fixed[0] = fixed[nk - 1] = fixed[kp] = 1;
	v[kp] = w->peak;
	for (int pass = 0; pass < EXPORT_FIT_PASSES; pass++) {
		double imp = 0, cw = 0, mu;
		int again = 0;
		memcpy(d, d0, nk * sizeof(double));
		memcpy(o, o0, nk * sizeof(double));
		memcpy(r, r0, nk * sizeof(double));
		for (size_t k = 0; k < nk; k++) {
			double lo = k > 0 ? tau[k - 1] : tau[0], hi = k + 1 < nk ? tau[k + 1] : tau[k];
			c[k] = fixed[k] ? 0 : 0.5 * (hi - lo);
			if (!fixed[k])
				continue;
			if (k > 0 && !fixed[k - 1])
				r[k - 1] -= o0[k - 1] * v[k];
			if (k + 1 < nk && !fixed[k + 1])
				r[k + 1] -= o0[k] * v[k];
		}
		for (size_t k = 0; k < nk; k++)
			if (fixed[k]) {
				d[k] = 1;
				r[k] = v[k];
				o[k] = 0;
				if (k > 0)
					o[k - 1] = 0;
			}
		tri_solve(d, o, r, nk, u, sc);
		tri_solve(d, o, c, nk, x, sc);
		for (size_t k = 0; k < nk; k++) {
			double lo = k > 0 ? tau[k - 1] : tau[0], hi = k + 1 < nk ? tau[k + 1] : tau[k];
			imp += 0.5 * (hi - lo) * u[k];
			cw += c[k] * x[k];
		}
		mu = cw > 0 ? (target - imp) / cw : 0;
		for (size_t k = 0; k < nk; k++) {
			if (fixed[k])
				continue;
			v[k] = u[k] + mu * x[k];
			if (v[k] < 0 || v[k] > w->peak) {
				v[k] = v[k] < 0 ? 0 : w->peak;
				fixed[k] = 1;
				again = 1;
			}
		}
		if (!again)
			break;
	}
out:
	free(buf);
	free(fixed);
	return rc;
}

static double round_to(double v, double res)
{
	return round(v / res) * res;
}

/*
 * The export of the first K points of order: knot times rounded to
 * CURVE_EXPORT_TIME_RES_S (a knot that falls on its neighbour's time is
 * dropped, never the peak or the closing zero), values fitted
 * (fit_values) and rounded to CURVE_EXPORT_THRUST_RES_N, an interior
 * value that would round to 0 written as one unit (as motor_write_eng
 * does: no zero before the end). cand gets the points (t > 0).
 */
static int export_points(const struct work *w, const size_t *order, size_t K,
			 double target_ns, struct motor_curve *cand)
{
	unsigned char *mark = calloc(w->m, 1);
	double *tau = malloc((K + 1) * sizeof(double)), *v = malloc((K + 1) * sizeof(double));
	size_t *idx = malloc((K + 1) * sizeof(size_t)), nk = 0, kp = 0;
	int rc = 0;

	motor_curve_free(cand);
	motor_curve_init(cand);
	if (!mark || !tau || !v || !idx) {
		rc = AD_ERR_NOMEM;
		goto out;
	}
	mark[0] = 1;
	for (size_t i = 0; i < K; i++)
		mark[order[i]] = 1;
	for (size_t j = 0; j < w->m; j++) {
		double tj;
		if (!mark[j])
			continue;
		tj = j == 0 ? 0 : round_to(w->t[j], CURVE_EXPORT_TIME_RES_S);
		if (nk > 0 && !(tj > tau[nk - 1])) {
			/* keep the special one of the two (origin, peak, end) */
			if (j != w->ipk && j != w->m - 1)
				continue;
			if (nk == 1)
				tj = tau[0] + CURVE_EXPORT_TIME_RES_S;
			else
				nk--;
		}
		idx[nk] = j;
		tau[nk++] = tj;
	}
	for (size_t k = 0; k < nk; k++)
		if (idx[k] == w->ipk)
			kp = k;
	if (nk < 3) {
		rc = AD_ERR_NUMERIC;	/* the origin, the peak and the end at least */
		goto out;
	}
	if ((rc = fit_values(w, w->f, tau, nk, kp, target_ns, v)) != 0)
		goto out;
	cand->t_s = malloc((nk - 1) * sizeof(double));
	cand->f_n = malloc((nk - 1) * sizeof(double));
	if (!cand->t_s || !cand->f_n) {
		rc = AD_ERR_NOMEM;
		goto out;
	}
	for (size_t k = 1; k < nk; k++) {
		double val = k + 1 == nk ? 0 : round_to(v[k], CURVE_EXPORT_THRUST_RES_N);
		if (k + 1 < nk && val < CURVE_EXPORT_THRUST_RES_N)
			val = CURVE_EXPORT_THRUST_RES_N;
		cand->t_s[k - 1] = tau[k];
		cand->f_n[k - 1] = val;
	}
	cand->n = nk - 1;
out:
	free(mark);
	free(tau);
	free(v);
	free(idx);
	return rc;
}

/*
 * The rules an export keeps (curve_export): returns 0 when cand keeps
 * them all, else 1 with what it breaks in why ("has ..." completing "the
 * N-point export ...").
 */
static int export_rules(const struct motor_curve *cand, const struct curve_stats *rep,
			double imp_tol_rel, struct curve_stats *st, char *why, size_t size)
{
	double e_imp, e_burn;

	if (curve_stats_motor(cand, st, NULL) != 0) {
		snprintf(why, size, "has no burn");
		return 1;
	}
	e_imp = (st->total_impulse_ns - rep->total_impulse_ns) / rep->total_impulse_ns;
	e_burn = (st->burn_time_s - rep->burn_time_s) / rep->burn_time_s;
	if (strcmp(st->impulse_class, rep->impulse_class) != 0) {
		snprintf(why, size, "would change the impulse class: %.9g N s is %s, the "
			 "measured %.9g N s is %s", st->total_impulse_ns, st->impulse_class,
			 rep->total_impulse_ns, rep->impulse_class);
		return 1;
	}
	if (fabs(e_imp) > imp_tol_rel) {
		snprintf(why, size, "has %.6g N s, %.3f %% from the measured %.6g N s (more "
			 "than %.3g %%)", st->total_impulse_ns, 100 * e_imp,
			 rep->total_impulse_ns, 100 * imp_tol_rel);
		return 1;
	}
	if (fabs(e_burn) > CURVE_EXPORT_BURN_REL) {
		snprintf(why, size, "has a burn time of %.4f s, %.2f %% from the measured "
			 "%.4f s (more than %.3g %%)", st->burn_time_s, 100 * e_burn,
			 rep->burn_time_s, 100 * CURVE_EXPORT_BURN_REL);
		return 1;
	}
	if (fabs(st->peak_thrust_n - rep->peak_thrust_n) > 0.5 * CURVE_EXPORT_THRUST_RES_N + 1e-9) {
		snprintf(why, size, "peaks at %.3f N, not at the measured %.3f N",
			 st->peak_thrust_n, rep->peak_thrust_n);
		return 1;
	}
	return 0;
}

/* Largest |export - dense| at the dense samples (the export's own
 * interpolation, motor_thrust_at). */
static double export_deviation(const struct work *w, const struct motor_curve *cand)
{
	double worst = 0;

	for (size_t j = 0; j < w->m; j++) {
		double d = fabs(motor_thrust_at(cand, w->t[j]) - w->f[j]);
		if (d > worst)
			worst = d;
	}
	return worst;
}

int curve_export(const double *t_s, const double *f_n, size_t n,
		 const struct curve_stats *rep_st, const struct curve_export_opts *o,
		 struct motor_curve *out, struct curve_export_report *rep,
		 struct ad_error *err)
{
	struct work w = { 0 };
	struct motor_curve cand;
	struct curve_stats st;
	size_t max_points = o && o->max_points ? o->max_points : CURVE_EXPORT_POINTS;
	size_t *order = NULL, n_order = 0, kmax, k0, needed = 0;
	double tol, imp_tol;
	char why[256] = "", why_k[256];
	int rc, fail;

	motor_curve_init(out);
	motor_curve_init(&cand);
	if (rep)
		memset(rep, 0, sizeof(*rep));
	if (max_points < 3)
		return ad_error_set(err, AD_ERR_ARG,
				    "an export needs at least 3 points, not %zu", max_points);
	if (n < 2 || !(rep_st->total_impulse_ns > 0) || !(rep_st->burn_time_s > 0))
		return ad_error_set(err, AD_ERR_NUMERIC, "no burn found: nothing to export");
	if ((rc = work_build(t_s, f_n, n, rep_st, &w, err)) != 0)
		goto out;
	/* the noise of the smoothed curve, and of a sample against the chord
	 * between two noisy ends (up to sqrt 2 of it) */
	tol = (sqrt(2 * log((double)w.m)) + EXPORT_NOISE_MARGIN) * (o ? o->noise_rms_n : 0) *
	      sqrt(2.0 / (double)(2 * w.h + 1));
	tol = fmax(tol, EXPORT_MIN_DEV_REL * w.peak);
	imp_tol = fmax(CURVE_EXPORT_IMPULSE_REL,
		       o ? o->impulse_uncertainty_ns / rep_st->total_impulse_ns : 0);
	kmax = max_points + (max_points > EXPORT_SEARCH_EXTRA ? max_points : EXPORT_SEARCH_EXTRA);
	if (kmax > w.m - 1)
		kmax = w.m - 1;
	order = malloc((kmax + 2) * sizeof(size_t));
	if (!order || dp_order(&w, kmax, tol, o && o->noise_rms_n > 0, order, &n_order) != 0) {
		rc = ad_error_set(err, AD_ERR_NOMEM, "out of memory");
		goto out;
	}
	k0 = max_points < n_order ? max_points : n_order;
	for (size_t K = k0; K <= n_order; K++) {
		rc = export_points(&w, order, K, rep_st->total_impulse_ns, &cand);
		if (rc == AD_ERR_NOMEM) {
			rc = ad_error_set(err, AD_ERR_NOMEM, "out of memory");
			goto out;
		}
		if (rc) {
			rc = ad_error_set(err, AD_ERR_NUMERIC, "no burn found: the curve has no "
					  "points to export between %.6g and %.6g s",
					  rep_st->thrust_start_s, rep_st->thrust_end_s);
			goto out;
		}
		fail = export_rules(&cand, rep_st, imp_tol, &st, K == k0 ? why : why_k,
				    sizeof(why));
		if (!fail && K == k0)
			break;
		if (!fail) {
			needed = cand.n;
			break;
		}
	}
	if (why[0]) {
		size_t got = k0;
		motor_curve_free(&cand);
		if (rep)
			rep->points_needed = needed;
		rc = needed ? ad_error_set(err, AD_ERR_NUMERIC,
					   "the %zu-point export %s; %zu points keep it "
					   "(--points %zu)", got, why, needed, needed)
			    : ad_error_set(err, AD_ERR_NUMERIC,
					   "the %zu-point export %s; no export of up to %zu "
					   "points keeps it", got, why, n_order);
		goto out;
	}
	if (rep) {
		rep->points = cand.n;
		rep->st = st;
		rep->impulse_error_rel = (st.total_impulse_ns - rep_st->total_impulse_ns) /
					 rep_st->total_impulse_ns;
		rep->burn_time_error_rel = (st.burn_time_s - rep_st->burn_time_s) /
					   rep_st->burn_time_s;
		rep->max_deviation_n = export_deviation(&w, &cand);
	}
	*out = cand;
	motor_curve_init(&cand);
out:
	motor_curve_free(&cand);
	free(order);
	free(w.t);
	free(w.f);
	free(w.s);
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

int curve_export_reduce(const double *t, const double *f, size_t n, double start_s, double end_s,
		 size_t max_points, double rel_tol, struct motor_curve *out, struct ad_error *err)
{
	size_t cap = n + 2, k = 0;
	double *ct = malloc(cap * sizeof(double)), *cf = malloc(cap * sizeof(double));
	int rc;

	if (!ct || !cf) {
		free(ct);
		free(cf);
		return ad_error_set(err, AD_ERR_NOMEM, "out of memory");
	}
	ct[k] = 0;
	cf[k++] = 0;
	for (size_t i = 0; i < n; i++)
		if (t[i] > start_s && t[i] < end_s) {
			ct[k] = t[i] - start_s;
			cf[k++] = f[i] > 0 ? f[i] : 0;
		}
	if (end_s - start_s > ct[k - 1]) {
		ct[k] = end_s - start_s;
		cf[k++] = 0;
	}
	rc = curve_reduce(ct, cf, k, max_points, rel_tol, out, err);
	free(ct);
	free(cf);
	return rc;
}
