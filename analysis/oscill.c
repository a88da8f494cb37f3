/*
 * oscill.c - the estimators of a free decay and the whole analysis of one
 * (see oscill.h; formulas in docs/stability.md, after Mandell's analysis of
 * a pivoted model's free decay). The coefficients that follow are in
 * oscill_coeff.c, finding the releases in a record in oscill_record.c.
 */
#include "analysis/oscill.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_blas.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_matrix.h>
#include <gsl/gsl_multifit_nlinear.h>
#include <gsl/gsl_vector.h>

#include "analysis/oscill_fit.h"
#include "analysis/spectrum.h"
#include "common/util.h"

/* Zero padding of the coarse spectral search, and a cap on its length. */
#define FFT_PAD_MAX 16u
#define FFT_PADDED_MAX (1u << 20)
/* A peak-to-peak amplitude counts while it is this many of its own sigmas. */
#define LOGDEC_MIN_PP_SIGMA 10.0
/* NLS stopping rules (GSL driver): step and gradient tolerances. */
#define NLS_XTOL 1e-12
#define NLS_GTOL 1e-13
#define NLS_MAXITER 200
/* Residuals with a lag-1 autocorrelation above this are not white. */
#define OSCILL_WHITE_LAG1 0.5


void oscill_mean_stderr(const double *v, size_t n, double *mean, double *stderr_out)
{
	double m = 0.0, s = 0.0;

	for (size_t i = 0; i < n; i++)
		m += v[i];
	m = n ? m / (double)n : NAN;
	for (size_t i = 0; i < n; i++)
		s += oscill_sq(v[i] - m);
	*mean = m;
	*stderr_out = n > 1 ? sqrt(s / (double)(n - 1) / (double)n) : 0.0;
}

int oscill_cmp_double(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;
	return (x > y) - (x < y);
}

int oscill_linfit(const double *t, const double *y, const double *w, size_t n, double *a,
		  double *b, double *se_b, double *se_a, double *cov_ab)
{
	double sw = 0, st = 0, sy = 0, stt = 0, sty = 0, rss = 0, tm, ym, d;

	if (n < 3)
		return -1;
	for (size_t i = 0; i < n; i++) {
		double wi = w ? w[i] : 1.0;
		sw += wi;
		st += wi * t[i];
		sy += wi * y[i];
	}
	tm = st / sw;
	ym = sy / sw;
	for (size_t i = 0; i < n; i++) {
		double wi = w ? w[i] : 1.0;
		stt += wi * oscill_sq(t[i] - tm);
		sty += wi * (t[i] - tm) * (y[i] - ym);
	}
	if (!(stt > 0))
		return -1;
	*b = sty / stt;
	*a = ym - *b * tm;
	for (size_t i = 0; i < n; i++) {
		double wi = w ? w[i] : 1.0;
		rss += wi * oscill_sq(y[i] - *a - *b * t[i]);
	}
	d = rss / (double)(n - 2);
	*se_b = sqrt(d / stt);
	if (se_a)
		*se_a = sqrt(d * (1.0 / sw + tm * tm / stt));
	if (cov_ab)
		*cov_ab = -tm * d / stt;
	return 0;
}

/* ---- spectrum -------------------------------------------------------- */

/*
 * DTFT of y (mean already removed) at f: X = sum y_k e^{-i 2 pi f k / fs},
 * and optionally its derivative in f. The phasor is advanced by complex
 * multiplication and re-seeded from sincos every 256 samples to keep the
 * rounding bounded.
 */
static void dtft(const double *y, size_t n, double rate_hz, double f, double *re, double *im,
		 double *dre, double *dim)
{
	double th = -2.0 * AD_PI * f / rate_hz, cr = cos(th), ci = sin(th);
	double pr = 1.0, pi = 0.0, xr = 0, xi = 0, dr = 0, di = 0;

	for (size_t k = 0; k < n; k++) {
		if ((k & 255u) == 0) {
			pr = cos(th * (double)k);
			pi = sin(th * (double)k);
		}
		xr += y[k] * pr;
		xi += y[k] * pi;
		if (dre) {
			/* d/df of e^{-i 2 pi f t}: -i 2 pi t e^{...} */
			double tk = (double)k / rate_hz;
			dr += y[k] * tk * pi * 2.0 * AD_PI;
			di += -y[k] * tk * pr * 2.0 * AD_PI;
		}
		double npr = pr * cr - pi * ci;
		pi = pr * ci + pi * cr;
		pr = npr;
	}
	*re = xr;
	*im = xi;
	if (dre) {
		*dre = dr;
		*dim = di;
	}
}

static double dtft_power(const double *y, size_t n, double rate_hz, double f)
{
	double re, im;
	dtft(y, n, rate_hz, f, &re, &im, NULL, NULL);
	return re * re + im * im;
}

/*
 * The FFT method. Coarse search: the analysis/spectrum.c peak on the
 * zero-padded transform (rectangular window: the decay is its own
 * window). Refinement: golden-section search of the record's DTFT power
 * over +-1 padded bin, so the answer is the periodogram's true maximum and
 * not an interpolation formula's approximation of it.
 *
 * Standard error: with x = s + e (white e, std sigma), the maximum f0 of
 * P = |X|^2 moves by -dP'/P'' where dP' = sum e_k g_k,
 * g_k = 2 Re(e^{+i th_k} X') + 2 Re(conj(X) (-i 2 pi t_k) e^{-i th_k}),
 * so std(f0) = sigma sqrt(sum g_k^2) / |P''|.
 */
int oscill_fft_frequency(const double *x, size_t n, double rate_hz, double fmin_hz,
			 double fmax_hz, double sigma, struct oscill_method *out,
			 struct ad_error *err)
{
	struct spectrum_peak pk;
	unsigned pad = FFT_PAD_MAX;
	double *y = NULL, mean = 0, lo, hi, a, b, c1, c2, p1, p2;
	const double gr = 0.6180339887498949;
	int rc;

	memset(out, 0, sizeof(*out));
	if (n < 16)
		return ad_error_set(err, AD_ERR_NUMERIC, "record too short for a spectrum (%zu samples)", n);
	while (pad > 1 && (size_t)pad * n > FFT_PADDED_MAX)
		pad /= 2;
	rc = spectrum_find_peak(x, n, rate_hz, fmin_hz, fmax_hz, SPECTRUM_RECT, pad, 0.0, &pk, err);
	if (rc < 0)
		return rc;
	y = malloc(n * sizeof(*y));
	if (!y)
		return ad_error_set(err, AD_ERR_NOMEM, "out of memory");
	for (size_t i = 0; i < n; i++)
		mean += x[i];
	mean /= (double)n;
	for (size_t i = 0; i < n; i++)
		y[i] = x[i] - mean;

	lo = pk.freq_hz - pk.bin_hz;
	hi = pk.freq_hz + pk.bin_hz;
	if (lo < fmin_hz)
		lo = fmin_hz;
	a = lo;
	b = hi;
	c1 = b - gr * (b - a);
	c2 = a + gr * (b - a);
	p1 = dtft_power(y, n, rate_hz, c1);
	p2 = dtft_power(y, n, rate_hz, c2);
	while (b - a > 1e-10 * pk.freq_hz + 1e-14) {
		if (p1 > p2) {
			b = c2;
			c2 = c1;
			p2 = p1;
			c1 = b - gr * (b - a);
			p1 = dtft_power(y, n, rate_hz, c1);
		} else {
			a = c1;
			c1 = c2;
			p1 = p2;
			c2 = a + gr * (b - a);
			p2 = dtft_power(y, n, rate_hz, c2);
		}
	}
	out->freq_hz = 0.5 * (a + b);
	out->valid = 1;
	out->has_damping = 0;
	snprintf(out->note, sizeof(out->note), "spectral peak (pad %ux, DTFT-refined)", pad);

	if (sigma > 0) {
		double f0 = out->freq_hz, xr, xi, dr, di, h, pp, g2 = 0;
		double th = -2.0 * AD_PI * f0 / rate_hz;

		dtft(y, n, rate_hz, f0, &xr, &xi, &dr, &di);
		h = 1e-3 * rate_hz / (double)n;
		pp = (dtft_power(y, n, rate_hz, f0 + h) - 2.0 * dtft_power(y, n, rate_hz, f0) +
		      dtft_power(y, n, rate_hz, f0 - h)) / (h * h);
		for (size_t k = 0; k < n; k++) {
			double ang = th * (double)k, cs = cos(ang), sn = sin(ang);
			double tk = (double)k / rate_hz;
			/* ang = -theta_k: e^{+i theta_k} = cs - i sn; Re((cs - i sn) X') */
			double t1 = cs * dr + sn * di;
			/* conj(X) (-i 2 pi t) (cs + i sn) */
			double wr = 2.0 * AD_PI * tk * sn, wi = -2.0 * AD_PI * tk * cs;
			double t2 = xr * wr + xi * wi;	/* Re((xr - i xi)(wr + i wi)) */
			double g = 2.0 * (t1 + t2);
			g2 += g * g;
		}
		out->freq_stderr_hz = pp != 0 ? sigma * sqrt(g2) / fabs(pp) : NAN;
	} else {
		out->freq_stderr_hz = NAN;
	}
	free(y);
	return 0;
}

/* ---- extrema and the decrements --------------------------------------- */

/*
 * Least-squares parabola x = a + b u + c u^2 over u = -q..q around sample
 * i (symmetric, so b decouples). Returns 0 and the vertex offset (samples)
 * and value, or -1 if the parabola is not an extremum of the expected
 * kind inside the window.
 */
struct oscill_quad_sums oscill_quad_sums(const double *x, size_t i, size_t q, double du,
				        double x0)
{
	struct oscill_quad_sums m = { 0, 0, 0, 0, 0, 0 };

	for (long u = -(long)q; u <= (long)q; u++) {
		double uu = (double)u * du, v = x[(long)i + u] - x0;
		m.s0 += 1;
		m.s2 += uu * uu;
		m.s4 += uu * uu * uu * uu;
		m.sx += v;
		m.sux += uu * v;
		m.su2x += uu * uu * v;
	}
	return m;
}

static int parabola(const double *x, size_t i, size_t q, int is_max, double *du, double *val,
		    double *rms)
{
	struct oscill_quad_sums m = oscill_quad_sums(x, i, q, 1.0, 0.0);
	double s0 = m.s0, s2 = m.s2, s4 = m.s4, sx = m.sx, sux = m.sux, su2x = m.su2x;
	double a, b, c, det, rss = 0;

	b = sux / s2;
	det = s0 * s4 - s2 * s2;
	a = (sx * s4 - s2 * su2x) / det;
	c = (s0 * su2x - s2 * sx) / det;
	if ((is_max && !(c < 0)) || (!is_max && !(c > 0)))
		return -1;
	*du = -b / (2.0 * c);
	if (fabs(*du) > (double)q)
		return -1;
	*val = a - b * b / (4.0 * c);
	for (long u = -(long)q; u <= (long)q; u++) {
		double uu = (double)u;
		rss += oscill_sq(x[(long)i + u] - a - b * uu - c * uu * uu);
	}
	*rms = sqrt(rss / (s0 - 3.0));
	return 0;
}

int oscill_find_extrema(const double *x, size_t n, double rate_hz, double freq_hz,
			double noise_floor, struct oscill_extremum **ext, size_t *n_ext,
			struct ad_error *err)
{
	double period = rate_hz / freq_hz;	/* samples */
	size_t w = (size_t)(period / 4.0), q = (size_t)lround(period / 8.0), cap, m = 0;
	struct oscill_extremum *e;

	*ext = NULL;
	*n_ext = 0;
	if (q < 2)
		return ad_error_set(err, AD_ERR_NUMERIC,
				    "%.1f samples per period: too few to locate extrema (need >= 16)",
				    period);
	if (w < q)
		w = q;
	cap = (size_t)(2.0 * (double)n / period) + 4;
	e = calloc(cap, sizeof(*e));
	if (!e)
		return ad_error_set(err, AD_ERR_NOMEM, "out of memory");
	for (size_t i = q; i + q < n && m < cap; i++) {
		int is_max = 1, is_min = 1;
		size_t lo = i >= w ? i - w : 0, hi = i + w < n ? i + w : n - 1;
		double du, val, rms;

		/* strict extremum over +-1/4 period (ties: the first sample wins) */
		for (size_t k = lo; k <= hi && (is_max || is_min); k++) {
			if (k == i)
				continue;
			if (k < i ? x[k] >= x[i] : x[k] > x[i])
				is_max = 0;
			if (k < i ? x[k] <= x[i] : x[k] < x[i])
				is_min = 0;
		}
		if (!is_max && !is_min)
			continue;
		if (parabola(x, i, q, is_max, &du, &val, &rms) < 0)
			continue;
		if (m > 0 && e[m - 1].is_max == is_max) {
			/* two of a kind in a row: keep the more extreme */
			if ((is_max && val > e[m - 1].value) || (!is_max && val < e[m - 1].value)) {
				e[m - 1].t_s = ((double)i + du) / rate_hz;
				e[m - 1].value = val;
			}
			continue;
		}
		if (m > 0 && noise_floor > 0 && fabs(val - e[m - 1].value) < noise_floor)
			break;
		e[m].t_s = ((double)i + du) / rate_hz;
		e[m].value = val;
		e[m].is_max = is_max;
		m++;
		i += q;	/* the next extremum is half a period away */
	}
	*ext = e;
	*n_ext = m;
	return 0;
}

/*
 * Peak-to-peak amplitudes of successive extrema and their mid times:
 * P_k = |v_k - v_{k+1}|, a zero offset cancels.
 */
static void peak_to_peak(const struct oscill_extremum *ext, size_t n_ext, double *t, double *p)
{
	for (size_t k = 0; k + 1 < n_ext; k++) {
		t[k] = 0.5 * (ext[k].t_s + ext[k + 1].t_s);
		p[k] = fabs(ext[k].value - ext[k + 1].value);
	}
}

/*
 * ln P_k = const - D t_k. Weights P_k^2: var(ln P) = var(P) / P^2 with
 * var(P) about the same for every pair. Successive P_k share an extremum
 * (correlation 1/2), which doubles the variance of a smooth linear
 * combination such as the slope: the standard error is scaled by sqrt 2.
 */
static int logdec_fit(const double *t, const double *p, size_t m, double sigma_pp, double *d,
		      double *se)
{
	double *lp = calloc(m + 1, sizeof(*lp)), *w = calloc(m + 1, sizeof(*w)), a, b, s;
	int rc = -1;

	if (!lp || !w)
		goto out;
	for (size_t k = 0; k < m; k++) {
		if (!(p[k] > 0))
			goto out;
		lp[k] = log(p[k]);
		w[k] = p[k] * p[k];
	}
	if (oscill_linfit(t, lp, w, m, &a, &b, &s, NULL, NULL) < 0)
		goto out;
	/*
	 * second pass: weights from the fitted envelope rather than from the
	 * noisy amplitudes themselves (which would favour upward errors)
	 */
	for (size_t k = 0; k < m; k++)
		w[k] = exp(2.0 * (a + b * t[k]));
	if (oscill_linfit(t, lp, w, m, &a, &b, &s, NULL, NULL) < 0)
		goto out;
	if (oscill_linfit(t, lp, w, m, &a, &b, &s, NULL, NULL) < 0)
		goto out;
	*d = -b;
	*se = s * sqrt(2.0);
	if (sigma_pp > 0) {
		/*
		 * the standard error white noise alone would give: weights
		 * 1/var(ln P_k) = P_k^2 / sigma_pp^2 (envelope values)
		 */
		double sw = 0, st = 0, stt = 0;
		for (size_t k = 0; k < m; k++) {
			double wk = w[k] / (sigma_pp * sigma_pp);
			sw += wk;
			st += wk * t[k];
		}
		for (size_t k = 0; k < m; k++)
			stt += w[k] / (sigma_pp * sigma_pp) * oscill_sq(t[k] - st / sw);
		*se = sqrt(2.0 / stt);
	}
	rc = 0;
out:
	free(lp);
	free(w);
	return rc;
}

int oscill_logdec(const struct oscill_extremum *ext, size_t n_ext, struct oscill_method *out,
		  struct ad_error *err)
{
	size_t m = n_ext ? n_ext - 1 : 0;
	double *t = NULL, *p = NULL, *idx = NULL, *tt = NULL, *wt = NULL, a, b, se;
	int rc = 0;

	memset(out, 0, sizeof(*out));
	if (n_ext < 4)
		return ad_error_set(err, AD_ERR_NUMERIC,
				    "only %zu extrema above the noise: need at least 4 for a decrement",
				    n_ext);
	t = malloc(m * sizeof(*t));
	p = malloc(m * sizeof(*p));
	idx = malloc(n_ext * sizeof(*idx));
	tt = malloc(n_ext * sizeof(*tt));
	wt = malloc(n_ext * sizeof(*wt));
	if (!t || !p || !idx || !tt || !wt) {
		rc = ad_error_set(err, AD_ERR_NOMEM, "out of memory");
		goto out;
	}
	peak_to_peak(ext, n_ext, t, p);
	if (logdec_fit(t, p, m, 0.0, &out->damping_per_s, &out->damping_stderr_per_s) < 0) {
		rc = ad_error_set(err, AD_ERR_NUMERIC, "logarithmic decrement: degenerate amplitudes");
		goto out;
	}
	/*
	 * extrema are half a period apart: t_k = t_0 + k T/2; weighted by
	 * amplitude^2, as a noisy extremum's timing error goes as 1/amplitude
	 */
	for (size_t k = 0; k < n_ext; k++) {
		idx[k] = (double)k;
		tt[k] = ext[k].t_s;
		wt[k] = ext[k].value * ext[k].value;
	}
	if (oscill_linfit(idx, tt, wt, n_ext, &a, &b, &se, NULL, NULL) < 0 || !(b > 0)) {
		rc = ad_error_set(err, AD_ERR_NUMERIC, "logarithmic decrement: extremum times degenerate");
		goto out;
	}
	out->freq_hz = 1.0 / (2.0 * b);
	out->freq_stderr_hz = se / (2.0 * b * b);
	out->has_damping = 1;
	out->valid = 1;
	snprintf(out->note, sizeof(out->note), "%zu extrema, %zu peak-to-peak amplitudes", n_ext, m);
out:
	free(t);
	free(p);
	free(idx);
	free(tt);
	free(wt);
	return rc;
}

/*
 * Feeny & Liang (1996), "A decrement method for the simultaneous
 * estimation of Coulomb and viscous friction", J. Sound Vib. 195(1):
 * with a dry-friction moment M_f the equilibrium shifts by
 * Delta = M_f / C1 against the motion each half cycle, so peak-to-peak
 * amplitudes obey P_{k+1} = r P_k - 2 Delta (1 + r), r = e^{-D pi / w_d}.
 */
int oscill_coulomb(const struct oscill_extremum *ext, size_t n_ext, double omega_d_rad_s,
		   double *damping_per_s, double *damping_stderr, double *delta_rad,
		   double *delta_stderr, struct ad_error *err)
{
	size_t m = n_ext > 2 ? n_ext - 2 : 0;
	double *t = NULL, *p = NULL, r, b, se_r, se_b, cov;
	int rc = 0;

	if (n_ext < 6)
		return ad_error_set(err, AD_ERR_NUMERIC,
				    "Coulomb friction: %zu extrema, need at least 6", n_ext);
	t = malloc((n_ext - 1) * sizeof(*t));
	p = malloc((n_ext - 1) * sizeof(*p));
	if (!t || !p) {
		rc = ad_error_set(err, AD_ERR_NOMEM, "out of memory");
		goto out;
	}
	peak_to_peak(ext, n_ext, t, p);
	/* regress P_{k+1} on P_k: x = p[0..m), y = p[1..m] */
	if (oscill_linfit(p, p + 1, NULL, m, &b, &r, &se_r, &se_b, &cov) < 0 || !(r > 0) || !(r < 1.0 + 1e-9)) {
		rc = ad_error_set(err, AD_ERR_NUMERIC,
				  "Coulomb friction: successive amplitudes do not decrease geometrically");
		goto out;
	}
	*damping_per_s = -log(r) * omega_d_rad_s / AD_PI;
	*damping_stderr = se_r * omega_d_rad_s / (AD_PI * r);
	*delta_rad = -b / (2.0 * (1.0 + r));
	{
		/* Delta(b, r): dD/db = -1/(2(1+r)), dD/dr = b / (2 (1+r)^2) */
		double gb = -1.0 / (2.0 * (1.0 + r)), grr = b / (2.0 * oscill_sq(1.0 + r));
		double v = gb * gb * se_b * se_b + grr * grr * se_r * se_r + 2.0 * gb * grr * cov;
		*delta_stderr = sqrt(v > 0 ? v : 0);
	}
out:
	free(t);
	free(p);
	return rc;
}

/* ---- nonlinear least squares ------------------------------------------ */

struct nls_data {
	const double *x;
	size_t n;
	double dt, t0;	/* t_i = t0 + i dt */
	int drift;
};

/* residual f_i = A e^{-D t} sin(w t + phi) + c (+ s t) - x_i */
static int nls_f(const gsl_vector *p, void *params, gsl_vector *f)
{
	const struct nls_data *d = params;
	double A = gsl_vector_get(p, 0), D = gsl_vector_get(p, 1), w = gsl_vector_get(p, 2);
	double ph = gsl_vector_get(p, 3), c = gsl_vector_get(p, 4);
	double s = d->drift ? gsl_vector_get(p, 5) : 0.0;

	for (size_t i = 0; i < d->n; i++) {
		double t = d->t0 + (double)i * d->dt;
		gsl_vector_set(f, i, A * exp(-D * t) * sin(w * t + ph) + c + s * t - d->x[i]);
	}
	return GSL_SUCCESS;
}

/* Jacobian columns (reference): [e s, -A t e s, A t e c, A e c, 1, t]. */
static int nls_df(const gsl_vector *p, void *params, gsl_matrix *J)
{
	const struct nls_data *d = params;
	double A = gsl_vector_get(p, 0), D = gsl_vector_get(p, 1), w = gsl_vector_get(p, 2);
	double ph = gsl_vector_get(p, 3);

	for (size_t i = 0; i < d->n; i++) {
		double t = d->t0 + (double)i * d->dt, e = exp(-D * t);
		double sn = sin(w * t + ph), cs = cos(w * t + ph);
		gsl_matrix_set(J, i, 0, e * sn);
		gsl_matrix_set(J, i, 1, -A * t * e * sn);
		gsl_matrix_set(J, i, 2, A * t * e * cs);
		gsl_matrix_set(J, i, 3, A * e * cs);
		gsl_matrix_set(J, i, 4, 1.0);
		if (d->drift)
			gsl_matrix_set(J, i, 5, t);
	}
	return GSL_SUCCESS;
}

/*
 * Amplitude and phase for given (D, w): the model is linear in
 * a = A cos phi, b = A sin phi and c (x = a e s0 + b e c0 + c with
 * s0 = sin wt, c0 = cos wt): a 3x3 normal-equation solve.
 */
static int linear_start(const double *x, size_t n, double dt, double D, double w, double *A,
			double *ph, double *c)
{
	double M[3][3] = { { 0 } }, v[3] = { 0 }, sol[3];

	for (size_t i = 0; i < n; i++) {
		double t = (double)i * dt, e = exp(-D * t);
		double g[3] = { e * sin(w * t), e * cos(w * t), 1.0 };
		for (int r = 0; r < 3; r++) {
			v[r] += g[r] * x[i];
			for (int k = 0; k < 3; k++)
				M[r][k] += g[r] * g[k];
		}
	}
	/* Gaussian elimination with partial pivoting */
	for (int col = 0; col < 3; col++) {
		int piv = col;
		for (int r = col + 1; r < 3; r++)
			if (fabs(M[r][col]) > fabs(M[piv][col]))
				piv = r;
		if (!(fabs(M[piv][col]) > 0))
			return -1;
		if (piv != col) {
			for (int k = 0; k < 3; k++) {
				double tmp = M[col][k];
				M[col][k] = M[piv][k];
				M[piv][k] = tmp;
			}
			double tmp = v[col];
			v[col] = v[piv];
			v[piv] = tmp;
		}
		for (int r = col + 1; r < 3; r++) {
			double f = M[r][col] / M[col][col];
			for (int k = col; k < 3; k++)
				M[r][k] -= f * M[col][k];
			v[r] -= f * v[col];
		}
	}
	for (int r = 2; r >= 0; r--) {
		double s = v[r];
		for (int k = r + 1; k < 3; k++)
			s -= M[r][k] * sol[k];
		sol[r] = s / M[r][r];
	}
	/* a e sin + b e cos = A e sin(wt + phi) with a = A cos phi, b = A sin phi */
	*A = hypot(sol[0], sol[1]);
	*ph = atan2(sol[1], sol[0]);
	*c = sol[2];
	return 0;
}

static double wrap_pi(double a)
{
	while (a > AD_PI)
		a -= 2.0 * AD_PI;
	while (a <= -AD_PI)
		a += 2.0 * AD_PI;
	return a;
}

static int nls_fit(const double *x, size_t n, double rate_hz, int drift, double D0, double w0,
		   struct oscill_result *res, struct ad_error *err)
{
	size_t p = drift ? 6 : 5;
	struct nls_data d = { x, n, 1.0 / rate_hz, 0.0, drift };
	gsl_multifit_nlinear_parameters prm = gsl_multifit_nlinear_default_parameters();
	gsl_multifit_nlinear_fdf fdf;
	gsl_multifit_nlinear_workspace *ws = NULL;
	gsl_vector *p0 = NULL;
	gsl_matrix *cov = NULL;
	double A0, ph0, c0, chi2, s2;
	int info = 0, st, rc = 0;

	if (n <= p + 2)
		return ad_error_set(err, AD_ERR_NUMERIC, "too few samples (%zu) for the fit", n);
	if (linear_start(x, n, d.dt, D0, w0, &A0, &ph0, &c0) < 0)
		return ad_error_set(err, AD_ERR_NUMERIC, "fit start: singular system");
	prm.trs = gsl_multifit_nlinear_trs_lm;
	prm.solver = gsl_multifit_nlinear_solver_cholesky;
	prm.scale = gsl_multifit_nlinear_scale_more;
	fdf.f = nls_f;
	fdf.df = nls_df;
	fdf.fvv = NULL;
	fdf.n = n;
	fdf.p = p;
	fdf.params = &d;
	ws = gsl_multifit_nlinear_alloc(gsl_multifit_nlinear_trust, &prm, n, p);
	p0 = gsl_vector_alloc(p);
	cov = gsl_matrix_alloc(p, p);
	if (!ws || !p0 || !cov) {
		rc = ad_error_set(err, AD_ERR_NOMEM, "out of memory for the fit (%zu samples)", n);
		goto out;
	}
	gsl_vector_set(p0, 0, A0);
	gsl_vector_set(p0, 1, D0);
	gsl_vector_set(p0, 2, w0);
	gsl_vector_set(p0, 3, ph0);
	gsl_vector_set(p0, 4, c0);
	if (drift)
		gsl_vector_set(p0, 5, 0.0);
	gsl_multifit_nlinear_init(p0, &fdf, ws);
	st = gsl_multifit_nlinear_driver(NLS_MAXITER, NLS_XTOL, NLS_GTOL, 0.0, NULL, NULL, &info, ws);
	if (st != GSL_SUCCESS && st != GSL_ENOPROG) {
		rc = ad_error_set(err, AD_ERR_NUMERIC, "nonlinear fit did not converge: %s",
				  gsl_strerror(st));
		goto out;
	}
	{
		const gsl_vector *pv = gsl_multifit_nlinear_position(ws);
		const gsl_vector *f = gsl_multifit_nlinear_residual(ws);
		gsl_matrix *J = gsl_multifit_nlinear_jac(ws);
		double A = gsl_vector_get(pv, 0), ph = gsl_vector_get(pv, 3);

		gsl_blas_ddot(f, f, &chi2);
		s2 = chi2 / (double)(n - p);
		gsl_multifit_nlinear_covar(J, 0.0, cov);
		if (A < 0) {
			A = -A;
			ph += AD_PI;
		}
		res->amplitude_rad = A;
		res->damping_per_s = gsl_vector_get(pv, 1);
		res->omega_d_rad_s = gsl_vector_get(pv, 2);
		res->phase_rad = wrap_pi(ph);
		res->offset_rad = gsl_vector_get(pv, 4);
		res->drift_rad_per_s = drift ? gsl_vector_get(pv, 5) : 0.0;
		res->amplitude_stderr_rad = sqrt(s2 * gsl_matrix_get(cov, 0, 0));
		res->damping_stderr_per_s = sqrt(s2 * gsl_matrix_get(cov, 1, 1));
		res->omega_d_stderr_rad_s = sqrt(s2 * gsl_matrix_get(cov, 2, 2));
		res->cov_damping_omega = s2 * gsl_matrix_get(cov, 1, 2);
		res->offset_stderr_rad = sqrt(s2 * gsl_matrix_get(cov, 4, 4));
		res->drift_stderr_rad_per_s = drift ? sqrt(s2 * gsl_matrix_get(cov, 5, 5)) : 0.0;
		res->residual_rms_rad = sqrt(s2);
		res->nls_iterations = gsl_multifit_nlinear_niter(ws);
		if (!isfinite(res->damping_per_s) || !isfinite(res->omega_d_rad_s) ||
		    !(res->omega_d_rad_s > 0)) {
			rc = ad_error_set(err, AD_ERR_NUMERIC, "nonlinear fit diverged");
			goto out;
		}
	}
out:
	gsl_multifit_nlinear_free(ws);
	gsl_vector_free(p0);
	gsl_matrix_free(cov);
	return rc;
}

/* ---- the whole analysis ----------------------------------------------- */

/*
 * Upward crossings of the mean with hysteresis (5 % of the largest
 * excursion, so that sensor noise in the settled tail does not count): a
 * rough frequency to choose the block length.
 */
static double rough_freq_hz(const double *x, size_t n, double rate_hz)
{
	double mean = 0, big = 0, h;
	size_t first = 0, last = 0, count = 0;
	int low = 0;

	for (size_t i = 0; i < n; i++)
		mean += x[i];
	mean /= (double)n;
	for (size_t i = 0; i < n; i++)
		if (fabs(x[i] - mean) > big)
			big = fabs(x[i] - mean);
	h = 0.05 * big;
	for (size_t i = 0; i < n; i++) {
		if (x[i] < mean - h)
			low = 1;
		else if (low && x[i] > mean + h) {
			low = 0;
			if (!count)
				first = i;
			last = i;
			count++;
		}
	}
	if (count < 3)
		return 0;
	return (double)(count - 1) * rate_hz / (double)(last - first);
}

/*
 * Random scatter of ln P_k about a smooth curve: the weighted (P^2)
 * residual variance per unit weight of a quadratic in t, which absorbs a
 * systematic change of slope (friction, nonlinearity) but not turbulence.
 */
static double quadratic_scatter(const double *t, const double *p, size_t m)
{
	double M[3][4] = { { 0 } }, c[3], rss = 0;

	if (m < 5)
		return 0;
	for (size_t k = 0; k < m; k++) {
		double w = p[k] * p[k], y = log(p[k]), g[3] = { 1, t[k], t[k] * t[k] };
		for (int r = 0; r < 3; r++) {
			M[r][3] += w * g[r] * y;
			for (int q = 0; q < 3; q++)
				M[r][q] += w * g[r] * g[q];
		}
	}
	for (int col = 0; col < 3; col++) {	/* SPD: no pivoting needed */
		if (!(M[col][col] > 0))
			return 0;
		for (int r = col + 1; r < 3; r++) {
			double f = M[r][col] / M[col][col];
			for (int q = col; q < 4; q++)
				M[r][q] -= f * M[col][q];
		}
	}
	for (int r = 2; r >= 0; r--) {
		double v = M[r][3];
		for (int q = r + 1; q < 3; q++)
			v -= M[r][q] * c[q];
		c[r] = v / M[r][r];
	}
	for (size_t k = 0; k < m; k++)
		rss += p[k] * p[k] * oscill_sq(log(p[k]) - c[0] - c[1] * t[k] - c[2] * t[k] * t[k]);
	return rss / (double)(m - 3);
}

/* Standard error of a third's slope with var(ln P_k) = s2 / P_k^2 (x 2: shared extrema). */
static double third_stderr(const double *t, const double *p, size_t m, double s2)
{
	double sw = 0, st = 0, stt = 0;

	for (size_t k = 0; k < m; k++) {
		sw += p[k] * p[k];
		st += p[k] * p[k] * t[k];
	}
	for (size_t k = 0; k < m; k++)
		stt += p[k] * p[k] * oscill_sq(t[k] - st / sw);
	return stt > 0 ? sqrt(2.0 * s2 / stt) : 0;
}

void oscill_result_free(struct oscill_result *res)
{
	if (!res)
		return;
	free(res->extrema);
	res->extrema = NULL;
	res->n_extrema = 0;
}

/*
 * Block averaging of an oversampled record (exact for the model, undone
 * by undo_block_average): blocks of *M samples when the record holds more
 * than 2 spp samples per rough period. *xb is malloc'd (NULL: no
 * averaging, x_in is used as it is).
 */
static int block_average(const double *x_in, size_t n_in, double rate_hz, int spp,
			 double **xb, size_t *n, unsigned *M, struct ad_error *err)
{
	double fr = rough_freq_hz(x_in, n_in, rate_hz);

	*xb = NULL;
	*n = n_in;
	*M = 1;
	if (!(spp > 0 && fr > 0 && rate_hz / fr > 2.0 * spp))
		return 0;
	*M = (unsigned)(rate_hz / (fr * spp));
	*n = n_in / *M;
	*xb = malloc(*n * sizeof(**xb));
	if (!*xb)
		return ad_error_set(err, AD_ERR_NOMEM, "out of memory");
	for (size_t j = 0; j < *n; j++) {
		double s = 0;
		for (unsigned k = 0; k < *M; k++)
			s += x_in[j * *M + k];
		(*xb)[j] = s / *M;
	}
	return 0;
}

/*
 * The noise (pass 1): the median parabola residual over candidate
 * extrema, the smallest third (late extrema, where misfit of the shape is
 * least), as the standard deviation of a peak-to-peak amplitude: a
 * parabola's value near its centre has var(a) = sigma^2 S4 / (S0 S4 - S2^2)
 * with S_j = sum u^j over u = -q..q, a peak-to-peak amplitude sqrt 2 times
 * that. q is the parabola's half width in samples.
 */
static int noise_pp(const double *x, size_t n, double rate_hz, struct oscill_result *res,
		    size_t q, double *sigma_pp, struct ad_error *err)
{
	size_t m = res->n_extrema, k = 0;
	double *r = malloc((m + 1) * sizeof(*r)), sigma, s0 = 0, s2 = 0, s4 = 0;

	if (!r)
		return ad_error_set(err, AD_ERR_NOMEM, "out of memory");
	for (size_t j = 0; j < m; j++) {
		double du, val, rms;
		size_t i = (size_t)lround(res->extrema[j].t_s * rate_hz);
		if (i >= q && i + q < n && parabola(x, i, q, res->extrema[j].is_max, &du, &val, &rms) == 0)
			r[k++] = rms;
	}
	qsort(r, k, sizeof(*r), oscill_cmp_double);
	sigma = k ? r[k / 3] : 0.0;
	free(r);
	for (long u = -(long)q; u <= (long)q; u++) {
		s0 += 1;
		s2 += (double)(u * u);
		s4 += (double)(u * u) * (double)(u * u);
	}
	*sigma_pp = sqrt(2.0) * sigma * sqrt(s4 / (s0 * s4 - s2 * s2));
	return 0;
}

/*
 * The extrema the decrements use (pass 2). The search reaches below the
 * floor; the cut is then made where the fitted envelope (not the noisy
 * amplitude itself) meets the floor, so that the last pairs kept are not
 * selected for upward noise. The sequence also ends at the first
 * extremum lost in the noise (a gap: successive extrema must be half a
 * period apart).
 */
static int select_extrema(const double *x, size_t n, double rate_hz, double pp_floor,
			  double min_cycles, struct oscill_result *res, struct ad_error *err)
{
	double half_s = 0.5 / res->fft.freq_hz;
	size_t k = 1;
	int rc;

	free(res->extrema);
	res->extrema = NULL;
	rc = oscill_find_extrema(x, n, rate_hz, res->fft.freq_hz, 0.5 * pp_floor, &res->extrema,
				 &res->n_extrema, err);
	if (rc < 0)
		return rc;
	res->cycles = res->n_extrema > 0 ? (double)(res->n_extrema - 1) / 2.0 : 0.0;
	if (res->n_extrema < 4 || res->cycles < min_cycles)
		return ad_error_set(err, AD_ERR_NUMERIC,
				    "%.1f cycles above the noise (need %.0f): the decay is overdamped, "
				    "too short or too noisy for a damping estimate",
				    res->cycles, min_cycles);
	while (k < res->n_extrema && res->extrema[k].t_s - res->extrema[k - 1].t_s < 1.5 * half_s)
		k++;
	res->n_extrema = k;
	if (res->n_extrema >= 4) {
		struct oscill_method m0;
		struct ad_error e2 = AD_ERROR_INIT(ad_error_log(err));
		if (oscill_logdec(res->extrema, res->n_extrema, &m0, &e2) == 0 && m0.damping_per_s > 0) {
			double p0 = fabs(res->extrema[0].value - res->extrema[1].value);
			double t0 = 0.5 * (res->extrema[0].t_s + res->extrema[1].t_s);
			size_t keep = 1;
			while (keep < res->n_extrema) {
				double tk = 0.5 * (res->extrema[keep - 1].t_s + res->extrema[keep].t_s);
				if (p0 * exp(-m0.damping_per_s * (tk - t0)) < pp_floor)
					break;
				keep++;
			}
			res->n_extrema = keep < 4 ? 4 : keep;
		}
	}
	return 0;
}

/* Lag-1 autocorrelation of the fit's residuals: about 0 white, about 1 turbulence. */
static double residual_lag1(const double *x, size_t n, double rate_hz,
			    const struct oscill_result *res)
{
	double r0 = 0, r1 = 0, prev = 0;

	for (size_t i = 0; i < n; i++) {
		double t = (double)i / rate_hz;
		double e = x[i] - (res->amplitude_rad * exp(-res->damping_per_s * t) *
					   sin(res->omega_d_rad_s * t + res->phase_rad) +
				   res->offset_rad + res->drift_rad_per_s * t);
		r0 += e * e;
		if (i)
			r1 += e * prev;
		prev = e;
	}
	return r0 > 0 ? r1 / r0 : 0;
}

/*
 * Residual whiteness (reference: turbulence is process noise filtered
 * into a narrow band at w_n). Correlated residuals mean the decay ends in
 * a random oscillation rather than in sensor noise: the amplitude floor
 * is then that of the residual itself (no averaging gain over a
 * parabola), and the decrement stops above it (Coulomb and the thirds see
 * all extrema). Raises *sigma_pp accordingly.
 */
static void turbulence_floor(struct oscill_result *res, double *sigma_pp, struct ad_error *err)
{
	size_t keep = 0;

	if (!(res->residual_lag1 > OSCILL_WHITE_LAG1 && sqrt(2.0) * res->residual_rms_rad > *sigma_pp))
		return;
	*sigma_pp = sqrt(2.0) * res->residual_rms_rad;
	while (keep + 1 < res->n_extrema &&
	       2.0 * res->amplitude_rad *
			       exp(-res->damping_per_s *
				   0.5 * (res->extrema[keep].t_s + res->extrema[keep + 1].t_s)) >=
		       LOGDEC_MIN_PP_SIGMA * *sigma_pp)
		keep++;
	keep++;	/* extrema = pairs + 1 */
	if (keep >= 4 && keep < res->n_extrema) {
		struct oscill_method m1;
		struct ad_error e2 = AD_ERROR_INIT(ad_error_log(err));
		if (oscill_logdec(res->extrema, keep, &m1, &e2) == 0)
			res->logdec = m1;
	}
}

/*
 * Block k averages t_k + u, u = 0..M-1 samples: the mean of
 * A e^{-Dt} sin(wt + phi) is A e^{-Dt_k} Im(e^{i(w t_k + phi)} G) with
 * G = (1/M) sum_u e^{(-D + i w) u dt}; undo the factor |G| and its phase
 * so A and phi refer to the raw samples. rate_hz is the averaged rate.
 */
static void undo_block_average(struct oscill_result *res, double rate_hz, unsigned M)
{
	double dt = 1.0 / (rate_hz * M), gr = 0, gi = 0;

	for (unsigned u = 0; u < M; u++) {
		double e = exp(-res->damping_per_s * u * dt);
		gr += e * cos(res->omega_d_rad_s * u * dt);
		gi += e * sin(res->omega_d_rad_s * u * dt);
	}
	gr /= M;
	gi /= M;
	res->amplitude_rad /= hypot(gr, gi);
	res->amplitude_stderr_rad /= hypot(gr, gi);
	res->phase_rad = wrap_pi(res->phase_rad - atan2(gi, gr));
	/* a block's mean of s t sits at its centre, (M - 1)/2 samples in */
	res->offset_rad -= res->drift_rad_per_s * (M - 1) * dt / 2.0;
}

/* The fit as one of the methods, and the record's signal-to-noise ratio. */
static void nls_method(struct oscill_result *res, unsigned M, int fit_drift)
{
	res->snr_db = 10.0 * log10(oscill_sq(res->amplitude_rad) /
				   (2.0 * oscill_sq(res->residual_rms_rad) * M));
	res->nls.valid = 1;
	res->nls.has_damping = 1;
	res->nls.freq_hz = res->omega_d_rad_s / (2.0 * AD_PI);
	res->nls.freq_stderr_hz = res->omega_d_stderr_rad_s / (2.0 * AD_PI);
	res->nls.damping_per_s = res->damping_per_s;
	res->nls.damping_stderr_per_s = res->damping_stderr_per_s;
	snprintf(res->nls.note, sizeof(res->nls.note), "Levenberg-Marquardt, %zu iterations%s",
		 res->nls_iterations, fit_drift ? ", with drift" : "");
}

/*
 * The early/late consistency check: D from the first and the last third
 * of the peak-to-peak amplitudes, each standard error at least what their
 * scatter about a smooth curve gives (sigma_pp_white: the white-noise
 * floor).
 */
static void consistency_thirds(struct oscill_result *res, double sigma_pp_white)
{
	size_t m = res->n_extrema - 1, third = m / 3;
	double *t = malloc(m * sizeof(*t)), *p = malloc(m * sizeof(*p)), s2q;

	if (t && p) {
		peak_to_peak(res->extrema, res->n_extrema, t, p);
		s2q = quadratic_scatter(t, p, m);
		if (logdec_fit(t, p, third, sigma_pp_white, &res->early_damping_per_s,
			       &res->early_stderr_per_s) == 0 &&
		    logdec_fit(t + m - third, p + m - third, third, sigma_pp_white,
			       &res->late_damping_per_s, &res->late_stderr_per_s) == 0) {
			double s;
			res->early_stderr_per_s = fmax(res->early_stderr_per_s,
						       third_stderr(t, p, third, s2q));
			res->late_stderr_per_s = fmax(res->late_stderr_per_s,
						      third_stderr(t + m - third, p + m - third,
								   third, s2q));
			s = hypot(res->early_stderr_per_s, res->late_stderr_per_s);
			res->consistency_valid = 1;
			res->inconsistent = fabs(res->early_damping_per_s - res->late_damping_per_s) >
					    OSCILL_CONSISTENCY_SIGMA * s;
		}
	}
	free(t);
	free(p);
}

/* The optional results: the FFT frequency's standard error, Feeny-Liang, the thirds. */
static void secondary_estimates(const double *x, size_t n, double rate_hz, double fmin,
				double fmax_hz, double sigma_pp_white, struct oscill_result *res,
				struct ad_error *err)
{
	struct oscill_method fm;
	struct ad_error e2 = AD_ERROR_INIT(ad_error_log(err));

	/* FFT frequency standard error with the fitted noise level */
	if (oscill_fft_frequency(x, n, rate_hz, fmin, fmax_hz, res->residual_rms_rad, &fm, &e2) == 0)
		res->fft.freq_stderr_hz = fm.freq_stderr_hz;
	if (oscill_coulomb(res->extrema, res->n_extrema, res->omega_d_rad_s,
			   &res->coulomb_damping_per_s, &res->coulomb_damping_stderr_per_s,
			   &res->coulomb_rad, &res->coulomb_stderr_rad, &e2) == 0)
		res->coulomb_valid = 1;
	if (res->n_extrema >= 10)
		consistency_thirds(res, sigma_pp_white);
}

int oscill_analyse(const double *x_in, size_t n_in, double rate_hz,
		   const struct oscill_opts *opts, struct oscill_result *res,
		   struct ad_error *err)
{
	struct oscill_opts o = { 0 };
	double *xb = NULL, fmin, fmax_hz, sigma_pp = 0, sigma_pp_white, w0, d0;
	const double *x;
	size_t n;
	unsigned M;
	int rc, spp;

	gsl_set_error_handler_off();	/* GSL must return codes, never abort */
	if (opts)
		o = *opts;
	memset(res, 0, sizeof(*res));
	if (o.min_cycles <= 0)
		o.min_cycles = OSCILL_MIN_CYCLES;
	spp = o.samples_per_period == 0 ? 64 : o.samples_per_period;
	if (!(rate_hz > 0) || n_in < 32)
		return ad_error_set(err, AD_ERR_NUMERIC,
				    "decay too short: %zu samples (need at least 32)", n_in);
	rc = block_average(x_in, n_in, rate_hz, spp, &xb, &n, &M, err);
	if (rc < 0)
		return rc;
	x = xb ? xb : x_in;
	rate_hz /= M;
	res->decimation = M;
	res->rate_hz = rate_hz;
	res->n_samples = n;

	fmin = o.fmin_hz > 0 ? o.fmin_hz : 0.05;
	fmax_hz = o.fmax_hz > 0 ? o.fmax_hz : rate_hz / 4.0;
	if (fmin < 1.5 * rate_hz / (double)n)
		fmin = 1.5 * rate_hz / (double)n;	/* at least ~1.5 cycles in the record */
	if (!(fmax_hz > fmin)) {
		rc = ad_error_set(err, AD_ERR_NUMERIC, "decay too short (%.3g s) for a frequency",
				  (double)n / rate_hz);
		goto out;
	}
	rc = oscill_fft_frequency(x, n, rate_hz, fmin, fmax_hz, 0.0, &res->fft, err);
	if (rc < 0) {
		ad_error_prefix(err, "spectrum");
		goto out;
	}
	rc = oscill_find_extrema(x, n, rate_hz, res->fft.freq_hz, 0.0, &res->extrema,
				 &res->n_extrema, err);
	if (rc < 0 ||
	    (rc = noise_pp(x, n, rate_hz, res, (size_t)lround(rate_hz / res->fft.freq_hz / 8.0),
			   &sigma_pp, err)) < 0 ||
	    (rc = select_extrema(x, n, rate_hz, LOGDEC_MIN_PP_SIGMA * sigma_pp, o.min_cycles, res,
				 err)) < 0)
		goto out;
	sigma_pp_white = sigma_pp;
	{
		struct ad_error e2 = AD_ERROR_INIT(ad_error_log(err));
		if (oscill_logdec(res->extrema, res->n_extrema, &res->logdec, &e2) < 0)
			snprintf(res->logdec.note, sizeof(res->logdec.note), "%.80s", e2.msg);
	}
	/* NLS started from the spectrum's frequency and the decrement's damping */
	w0 = 2.0 * AD_PI * res->fft.freq_hz;
	d0 = res->logdec.valid && res->logdec.damping_per_s > 0 ? res->logdec.damping_per_s
								 : 0.05 * w0;
	rc = nls_fit(x, n, rate_hz, o.fit_drift, d0, w0, res, err);
	if (rc < 0)
		goto out;
	res->residual_lag1 = residual_lag1(x, n, rate_hz, res);
	turbulence_floor(res, &sigma_pp, err);
	if (M > 1)
		undo_block_average(res, rate_hz, M);
	nls_method(res, M, o.fit_drift);
	secondary_estimates(x, n, rate_hz, fmin, fmax_hz, sigma_pp_white, res, err);
out:
	free(xb);
	return rc;
}

