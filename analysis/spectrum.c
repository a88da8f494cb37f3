/*
 * spectrum.c - FFTW-based spectra, spectral-peak search and zero-phase
 * frequency-domain filters. The only file that includes fftw3.h
 * (STYLE.md §5).
 *
 * Plans are made with FFTW_ESTIMATE: no timing measurements, so results
 * are reproducible run to run and planning costs microseconds. Transform
 * lengths are rounded up to a product of 2, 3, 5 and 7 so that FFTW uses
 * its fast codelets whatever the record length (a prime-length record of
 * 10^6 points would otherwise cost a Bluestein transform).
 */
#include "analysis/spectrum.h"

#include <fftw3.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "common/util.h"

/* Smallest m >= n whose only prime factors are 2, 3, 5, 7. */
static size_t spectrum_good_size(size_t n)
{
	for (size_t m = n < 2 ? 2 : n;; m++) {
		size_t r = m;
		static const size_t primes[] = { 2, 3, 5, 7 };
		for (size_t i = 0; i < AD_ARRAY_SIZE(primes); i++)
			while (r % primes[i] == 0)
				r /= primes[i];
		if (r == 1)
			return m;
	}
}

/* Window value w[i] for a record of n samples (periodic = 0: symmetric). */
static double window_value(enum spectrum_window win, size_t i, size_t n)
{
	if (win == SPECTRUM_HANN && n > 1)
		return 0.5 - 0.5 * cos(2.0 * AD_PI * (double)i / (double)(n - 1));
	return 1.0;
}

/*
 * Forward transform of the mean-removed, windowed x zero-padded to a good
 * size >= pad * n. Returns the complex bins (fftw_malloc'd, *n_fft points
 * in the time domain, *n_fft / 2 + 1 bins) and the window's coherent gain
 * sum(w) in *wsum, or NULL on allocation failure.
 */
static fftw_complex *forward_windowed(const double *x, size_t n,
				      enum spectrum_window win, unsigned pad,
				      size_t *n_fft, double *wsum)
{
	size_t nf = spectrum_good_size((size_t)(pad < 1 ? 1 : pad) * n);
	double *in = fftw_malloc(sizeof(double) * nf);
	fftw_complex *out = fftw_malloc(sizeof(fftw_complex) * (nf / 2 + 1));
	double mean = 0, ws = 0;
	fftw_plan plan;

	if (!in || !out) {
		fftw_free(in);
		fftw_free(out);
		return NULL;
	}
	for (size_t i = 0; i < n; i++)
		mean += x[i];
	mean /= (double)n;
	for (size_t i = 0; i < n; i++) {
		double w = window_value(win, i, n);
		in[i] = (x[i] - mean) * w;
		ws += w;
	}
	for (size_t i = n; i < nf; i++)
		in[i] = 0.0;
	plan = fftw_plan_dft_r2c_1d((int)nf, in, out, FFTW_ESTIMATE);
	fftw_execute(plan);
	fftw_destroy_plan(plan);
	fftw_free(in);
	*n_fft = nf;
	*wsum = ws;
	return out;
}

static double cabs2(const fftw_complex z)
{
	return hypot(z[0], z[1]);
}

int spectrum_amplitude(const double *x, size_t n, double rate_hz,
		       enum spectrum_window win, unsigned pad, double **freq_hz,
		       double **amp, size_t *n_bins, struct ad_error *err)
{
	size_t nf, nb;
	double ws;
	fftw_complex *X;
	double *f, *a;

	if (n < 4 || !(rate_hz > 0))
		return ad_error_set(err, AD_ERR_ARG,
				    "spectrum: need at least 4 samples and a positive rate "
				    "(got %zu samples at %g Hz)", n, rate_hz);
	X = forward_windowed(x, n, win, pad, &nf, &ws);
	if (!X)
		return ad_error_set(err, AD_ERR_NOMEM, "spectrum: out of memory");
	nb = nf / 2 + 1;
	f = malloc(sizeof(double) * nb);
	a = malloc(sizeof(double) * nb);
	if (!f || !a) {
		free(f);
		free(a);
		fftw_free(X);
		return ad_error_set(err, AD_ERR_NOMEM, "spectrum: out of memory");
	}
	for (size_t k = 0; k < nb; k++) {
		/* One-sided amplitude: a sinusoid of amplitude A reads A at its
		 * bin (DC and Nyquist are not doubled). */
		double scale = (k == 0 || (nf % 2 == 0 && k == nb - 1)) ? 1.0 : 2.0;
		f[k] = (double)k * rate_hz / (double)nf;
		a[k] = scale * cabs2(X[k]) / ws;
	}
	fftw_free(X);
	*freq_hz = f;
	*amp = a;
	*n_bins = nb;
	return 0;
}

double spectrum_tone_amplitude(const double *x, size_t n, double rate_hz,
			       double freq_hz, enum spectrum_window win)
{
	double mean = 0, ws = 0, re = 0, im = 0, w0 = 2 * AD_PI * freq_hz / rate_hz;
	/* rotating phasor updated by a complex multiply (renormalised) */
	double cr = 1, ci = 0, dr = cos(w0), di = -sin(w0);

	if (n == 0 || !(rate_hz > 0))
		return 0.0;
	for (size_t i = 0; i < n; i++)
		mean += x[i];
	mean /= (double)n;
	for (size_t i = 0; i < n; i++) {
		double w = window_value(win, i, n), v = (x[i] - mean) * w, t;
		re += v * cr;
		im += v * ci;
		ws += w;
		t = cr * dr - ci * di;
		ci = cr * di + ci * dr;
		cr = t;
		if ((i & 1023) == 1023) {
			double r = hypot(cr, ci);
			cr /= r;
			ci /= r;
		}
	}
	return 2.0 * hypot(re, im) / ws;
}

static int cmp_double(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;
	return (x > y) - (x < y);
}

/*
 * Peak search. The largest bin in [fmin, fmax] is refined with
 * Jacobsen's three-bin estimator (E. Jacobsen, P. Kootsookos, "Fast,
 * accurate frequency estimators", IEEE Signal Processing Magazine 24(3),
 * 2007): delta = -Re[(X[k+1] - X[k-1]) / (2 X[k] - X[k-1] - X[k+1])],
 * f = (k + delta) * fs / N. On a zero-padded transform (pad >= 4) its
 * bias is a small fraction of a padded bin for both windows; the test
 * suite checks |error| < 0.05 bin_hz on synthetic tones. The magnitude
 * at the refined frequency is read from a parabola through the three
 * magnitudes and scaled to a sinusoid's amplitude (2 |X| / sum w).
 */
int spectrum_find_peak(const double *x, size_t n, double rate_hz,
		       double fmin_hz, double fmax_hz, enum spectrum_window win,
		       unsigned pad, double min_snr_db, struct spectrum_peak *out,
		       struct ad_error *err)
{
	size_t nf, nb, k0, k1, kmax = 0, count = 0;
	double ws, best = -1, *mags = NULL, median;
	fftw_complex *X;
	int rc = 0;

	if (n < 8 || !(rate_hz > 0))
		return ad_error_set(err, AD_ERR_ARG,
				    "spectrum: need at least 8 samples and a positive rate "
				    "(got %zu samples at %g Hz)", n, rate_hz);
	if (!(fmin_hz >= 0) || !(fmax_hz > fmin_hz))
		return ad_error_set(err, AD_ERR_ARG,
				    "spectrum: bad search band [%g, %g] Hz", fmin_hz, fmax_hz);
	X = forward_windowed(x, n, win, pad, &nf, &ws);
	if (!X)
		return ad_error_set(err, AD_ERR_NOMEM, "spectrum: out of memory");
	nb = nf / 2 + 1;
	k0 = (size_t)ceil(fmin_hz * (double)nf / rate_hz);
	k1 = (size_t)floor(fmax_hz * (double)nf / rate_hz);
	if (k0 < 1)
		k0 = 1;		/* DC is the removed mean */
	if (k1 > nb - 2)
		k1 = nb - 2;	/* keep a neighbour on each side */
	if (k1 < k0 + 2) {
		rc = ad_error_set(err, AD_ERR_ARG,
				  "spectrum: band [%g, %g] Hz holds fewer than 3 bins "
				  "of %g Hz", fmin_hz, fmax_hz, rate_hz / (double)nf);
		goto cleanup;
	}
	mags = malloc(sizeof(double) * (k1 - k0 + 1));
	if (!mags) {
		rc = ad_error_set(err, AD_ERR_NOMEM, "spectrum: out of memory");
		goto cleanup;
	}
	for (size_t k = k0; k <= k1; k++) {
		double m = cabs2(X[k]);
		mags[count++] = m;
		if (m > best) {
			best = m;
			kmax = k;
		}
	}
	qsort(mags, count, sizeof(double), cmp_double);
	median = count % 2 ? mags[count / 2]
			   : 0.5 * (mags[count / 2 - 1] + mags[count / 2]);
	{
		double la = log(cabs2(X[kmax - 1]) + 1e-300), lb = log(best + 1e-300);
		double lc = log(cabs2(X[kmax + 1]) + 1e-300);
		double den = la - 2 * lb + lc;
		double delta = den < 0 ? 0.5 * (la - lc) / den : 0.0;

		/* A tone exactly on a bin of an unpadded rect transform has
		 * (numerically) empty neighbours: the bin is the answer. */
		if (cabs2(X[kmax - 1]) < 1e-9 * best && cabs2(X[kmax + 1]) < 1e-9 * best)
			delta = 0.0;

		if (delta > 0.5)
			delta = 0.5;
		if (delta < -0.5)
			delta = -0.5;
		out->freq_hz = ((double)kmax + delta) * rate_hz / (double)nf;
		out->magnitude = 2.0 * exp(lb - 0.25 * (la - lc) * delta) / ws;
		out->bin_hz = rate_hz / (double)nf;
		out->snr_db = median > 0 ? 20.0 * log10(best / median) : INFINITY;
	}
	if (out->snr_db < min_snr_db)
		rc = ad_error_set(err, AD_ERR_NUMERIC,
				  "spectrum: no peak in [%g, %g] Hz stands above the noise "
				  "(largest %.1f dB over the median, need %.1f dB)",
				  fmin_hz, fmax_hz, out->snr_db, min_snr_db);
cleanup:
	free(mags);
	fftw_free(X);
	return rc;
}

/* Gain of the raised-cosine low-pass at f: 1 below fc - tw/2, 0 above fc + tw/2. */
static double lowpass_gain(double f, double fc, double tw)
{
	double lo = fc - tw / 2, hi = fc + tw / 2;

	if (f <= lo)
		return 1.0;
	if (f >= hi)
		return 0.0;
	return 0.5 * (1.0 + cos(AD_PI * (f - lo) / tw));
}

/*
 * Gain of the notch at f: 0 within width/2 of the centre, rising along a
 * raised cosine to 1 over a further width/2 on each side (so a tone that
 * drifts within the stop band is removed completely and the shoulders do
 * not ring).
 */
static double notch_gain(double f, double fc, double width)
{
	double d = fabs(f - fc), h = width / 2;

	if (d <= h)
		return 0.0;
	if (d >= 2 * h)
		return 1.0;
	return 0.5 * (1.0 - cos(AD_PI * (d - h) / h));
}

/*
 * Applies a real, even gain in the frequency domain. The record is
 * extended at both ends by its point reflection (odd extension, as
 * scipy's filtfilt does: x[-i] = 2 x[0] - x[i]), which continues value
 * and slope, so a ramp or a tare offset passes without an edge
 * transient. The extended record (3n - 2 points) is padded to a good FFT
 * size with a straight line from its last value back to its first, so
 * the periodic continuation has no jump either; the wrap point is n
 * samples away from the data. A real gain has no phase: the filter is
 * zero-phase (like forward-backward filtering) with no start-up delay.
 */
static int filter_apply(double *x, size_t n, double rate_hz, int kind,
			double p1, double p2, struct ad_error *err)
{
	size_t ne = 3 * n - 2, nf = spectrum_good_size(ne), nb = nf / 2 + 1;
	double *buf = fftw_malloc(sizeof(double) * nf);
	fftw_complex *X = fftw_malloc(sizeof(fftw_complex) * nb);
	fftw_plan fwd, inv;

	if (!buf || !X) {
		fftw_free(buf);
		fftw_free(X);
		return ad_error_set(err, AD_ERR_NOMEM, "filter: out of memory");
	}
	fwd = fftw_plan_dft_r2c_1d((int)nf, buf, X, FFTW_ESTIMATE);
	inv = fftw_plan_dft_c2r_1d((int)nf, X, buf, FFTW_ESTIMATE);
	/* buf[0 .. n-2]: 2 x0 - x[n-1 .. 1]; buf[n-1 .. 2n-2]: x;
	 * buf[2n-1 .. 3n-3]: 2 x[n-1] - x[n-2 .. 0]. */
	for (size_t i = 1; i < n; i++)
		buf[n - 1 - i] = 2 * x[0] - x[i];
	memcpy(buf + n - 1, x, sizeof(double) * n);
	for (size_t i = 1; i < n; i++)
		buf[2 * n - 2 + i] = 2 * x[n - 1] - x[n - 1 - i];
	for (size_t i = ne; i < nf; i++) {
		double u = (double)(i - ne + 1) / (double)(nf - ne + 1);
		buf[i] = buf[ne - 1] + u * (buf[0] - buf[ne - 1]);
	}
	fftw_execute(fwd);
	for (size_t k = 0; k < nb; k++) {
		double f = (double)k * rate_hz / (double)nf;
		double g = kind == 0 ? lowpass_gain(f, p1, p2) : notch_gain(f, p1, p2);
		X[k][0] *= g / (double)nf;
		X[k][1] *= g / (double)nf;
	}
	fftw_execute(inv);
	memcpy(x, buf + n - 1, sizeof(double) * n);
	fftw_destroy_plan(fwd);
	fftw_destroy_plan(inv);
	fftw_free(buf);
	fftw_free(X);
	return 0;
}

/* The record and the filter's frequency (in (0, Nyquist)), for messages "FILTER: WHAT ...". */
static int filter_check(const char *filter, const char *what, size_t n, double rate_hz,
			double f_hz, struct ad_error *err)
{
	if (n < 2 || !(rate_hz > 0))
		return ad_error_set(err, AD_ERR_ARG,
				    "%s: need at least 2 samples and a positive rate", filter);
	if (!(f_hz > 0) || f_hz >= rate_hz / 2)
		return ad_error_set(err, AD_ERR_ARG, "%s: %s %g Hz must be in (0, %g) Hz (Nyquist)",
				    filter, what, f_hz, rate_hz / 2);
	return 0;
}

/* The narrowest edge or stop band: 4 bins of the extended record (a sharper one rings). */
static double filter_min_width_hz(size_t n, double rate_hz)
{
	return 4.0 * rate_hz / (3.0 * (double)n);
}

int spectrum_lowpass(double *x, size_t n, double rate_hz, double cutoff_hz,
		     double transition_hz, struct ad_error *err)
{
	int rc = filter_check("low-pass", "cutoff", n, rate_hz, cutoff_hz, err);

	if (rc)
		return rc;
	/* Default edge: a fifth of the cutoff, never sharper than the narrowest. */
	if (!(transition_hz > 0))
		transition_hz = 0.2 * cutoff_hz;
	if (transition_hz < filter_min_width_hz(n, rate_hz))
		transition_hz = filter_min_width_hz(n, rate_hz);
	return filter_apply(x, n, rate_hz, 0, cutoff_hz, transition_hz, err);
}

int spectrum_notch(double *x, size_t n, double rate_hz, double centre_hz,
		   double width_hz, struct ad_error *err)
{
	int rc = filter_check("notch", "centre", n, rate_hz, centre_hz, err);

	if (rc)
		return rc;
	if (!(width_hz > 0))
		return ad_error_set(err, AD_ERR_ARG,
				    "notch: width must be positive, got %g Hz", width_hz);
	if (width_hz < filter_min_width_hz(n, rate_hz))
		width_hz = filter_min_width_hz(n, rate_hz);
	return filter_apply(x, n, rate_hz, 1, centre_hz, width_hz, err);
}
