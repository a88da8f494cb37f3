/*
 * stand.c - the stand's second-order dynamics taken out of a thrust
 * record, and its natural frequency and damping from a free decay
 * (docs/analysis.md, "Stand compensation"; Doebelin ch. 3, Ogata sec. 5-3).
 */
#include "analysis/stand.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_statistics_double.h>
#include <gsl/gsl_sort.h>

#include "analysis/oscill.h"
#include "common/util.h"

/* The extension at each end: three periods of the cut-off, over which the
 * filter's impulse response (decaying as e^{-w_c t / sqrt 2}) falls
 * below 1e-5. */
#define PAD_PERIODS 3.0
#define PAD_MIN_SAMPLES 8
/* A cut-off at most this fraction of the rate (the bilinear transform's
 * prewarping diverges at the Nyquist frequency). */
#define LOWPASS_MAX_RATE_REL 0.45
/* Quadrature intervals of stand_noise_gain (Simpson). */
#define NOISE_GAIN_STEPS 8192
/* Tap test: the decay ends where the record last departs from its
 * median by more than 5 robust noise deviations (then a quarter of the
 * decay's length more: the last cycles under the noise still carry
 * some information and no bias). */
#define TAP_END_SIGMA 5.0
#define TAP_MIN_SAMPLES 64
#define MAD_TO_SIGMA 1.4826
/* The ringing alone: the record minus its zero-phase low-pass at half
 * the ringing's frequency (which keeps 1/(1 + 2^-4) = 94 % of it, a
 * constant factor that leaves its decay rate alone). */
#define RING_RESIDUAL_REL 0.5
/* Its fit searches the frequency within +-5 % of the detector's (which
 * is within 1 %; a wider band lets mains hum near a low ringing in). */
#define RING_BAND_REL 0.05
/* The decay's stretch (ring_stretch): blocks above 3 x the noise floor,
 * a rise by 25 % over the running minimum is a new excitation, and at
 * least 4 cycles (oscill_analyse wants 2 above the noise). */
#define RING_FLOOR_K 3.0
#define RING_REEXCITE 1.25
#define RING_MIN_BLOCKS 4
/* A fit below 20 dB (ringing amplitude against what the fit leaves, the
 * noise and the curve's own content) is refused: measured on the
 * simulated stand behind six real curves, the fits at 24-34 dB were
 * within 10 % of zeta, those at 7-17 dB off by up to a factor of two
 * (docs/analysis.md). */
#define RING_MIN_SNR_DB 10.0

double stand_lowpass_default_hz(double fn_hz, double rate_hz)
{
	double f = STAND_LOWPASS_REL * fn_hz, top = STAND_LOWPASS_MAX_RATE_REL * rate_hz;

	return f < top ? f : top;
}

/* ---- the Butterworth run both ways ------------------------------------- */

struct biquad {
	double b0, b1, b2, a1, a2;
};

/* Second-order Butterworth low-pass by the bilinear transform, the
 * cut-off prewarped: K = tan(pi fc / fs) (Oppenheim & Schafer,
 * Discrete-Time Signal Processing, sec. 7.1). */
static struct biquad butter2(double cutoff_hz, double rate_hz)
{
	double k = tan(AD_PI * cutoff_hz / rate_hz), q = sqrt(2.0), norm;
	struct biquad b;

	norm = 1.0 / (1.0 + q * k + k * k);
	b.b0 = k * k * norm;
	b.b1 = 2.0 * b.b0;
	b.b2 = b.b0;
	b.a1 = 2.0 * (k * k - 1.0) * norm;
	b.a2 = (1.0 - q * k + k * k) * norm;
	return b;
}

/* One pass (transposed direct form II) over y[0..n) in place, started in
 * the steady state of a constant input y[0] (the DC gain is 1). With
 * reverse, the pass runs from the end. */
static void biquad_pass(const struct biquad *b, double *y, size_t n, int reverse)
{
	double x0 = reverse ? y[n - 1] : y[0];
	double z2 = (b->b2 - b->a2) * x0, z1 = (b->b1 - b->a1) * x0 + z2;

	for (size_t k = 0; k < n; k++) {
		size_t i = reverse ? n - 1 - k : k;
		double x = y[i], out = b->b0 * x + z1;
		z1 = b->b1 * x - b->a1 * out + z2;
		z2 = b->b2 * x - b->a2 * out;
		y[i] = out;
	}
}

/* Samples added at each end of a record of n for a cut-off fc. */
static size_t pad_len(size_t n, double rate_hz, double cutoff_hz)
{
	double p = ceil(PAD_PERIODS * rate_hz / cutoff_hz);
	size_t l = p > (double)PAD_MIN_SAMPLES ? (size_t)p : PAD_MIN_SAMPLES;

	return l < n - 1 ? l : n - 1;
}

/* x extended by its point reflection at both ends into ext (n + 2 l),
 * then filtered forward and backward. */
static void filtfilt_padded(const double *x, size_t n, size_t l, const struct biquad *b,
			    double *ext)
{
	for (size_t k = 1; k <= l; k++) {
		ext[l - k] = 2.0 * x[0] - x[k];
		ext[l + n - 1 + k] = 2.0 * x[n - 1] - x[n - 1 - k];
	}
	memcpy(ext + l, x, n * sizeof(double));
	biquad_pass(b, ext, n + 2 * l, 0);
	biquad_pass(b, ext, n + 2 * l, 1);
}

static int check_lowpass(size_t n, double rate_hz, double cutoff_hz, struct ad_error *err)
{
	if (n < 4)
		return ad_error_set(err, AD_ERR_ARG,
				    "a zero-phase low-pass needs at least 4 samples, got %zu", n);
	if (!(rate_hz > 0) || !(cutoff_hz > 0) || cutoff_hz > LOWPASS_MAX_RATE_REL * rate_hz)
		return ad_error_set(err, AD_ERR_ARG,
				    "low-pass cut-off %.6g Hz: expected above 0 and at most "
				    "%.2g x the %.6g Hz sample rate", cutoff_hz,
				    LOWPASS_MAX_RATE_REL, rate_hz);
	return 0;
}

int stand_lowpass(double *x, size_t n, double rate_hz, double cutoff_hz,
		  struct ad_error *err)
{
	struct biquad b;
	double *ext;
	size_t l;
	int rc = check_lowpass(n, rate_hz, cutoff_hz, err);

	if (rc)
		return rc;
	b = butter2(cutoff_hz, rate_hz);
	l = pad_len(n, rate_hz, cutoff_hz);
	ext = malloc((n + 2 * l) * sizeof(double));
	if (!ext)
		return ad_error_set(err, AD_ERR_NOMEM, "out of memory");
	filtfilt_padded(x, n, l, &b, ext);
	memcpy(x, ext + l, n * sizeof(double));
	free(ext);
	return 0;
}

/* ---- the inversion ----------------------------------------------------- */

/*
 * Coefficients of out = y + c1 (y[i+1] - y[i-1]) + c2 (y[i+1] - 2 y[i] +
 * y[i-1]): the central differences have gains sin(theta)/T and
 * (2 sin(theta/2)/T)^2 at theta = w T; scaled by theta / sin(theta) and
 * (theta / (2 sin(theta/2)))^2 they are exact at f_n, where the stand's
 * gain 1/(2 zeta) makes the inversion most sensitive.
 */
static void inverse_coeffs(const struct stand_model *m, double rate_hz, double *c1,
			   double *c2)
{
	double w = 2 * AD_PI * m->natural_frequency_hz, T = 1.0 / rate_hz, th = w * T;
	double s2 = 2.0 * sin(0.5 * th) / T;	/* the second difference's w */

	*c1 = (2 * m->damping_ratio / w) * (th / sin(th)) / (2 * T);
	*c2 = 1.0 / (s2 * s2 * T * T);
}

static int check_model(const struct stand_model *m, double rate_hz, struct ad_error *err)
{
	double fn = m->natural_frequency_hz, z = m->damping_ratio;

	if (!(fn > 0) || !isfinite(fn))
		return ad_error_set(err, AD_ERR_ARG,
				    "stand natural frequency %.6g Hz: expected above 0", fn);
	if (fn > STAND_FN_MAX_RATE_REL * rate_hz)
		return ad_error_set(err, AD_ERR_ARG,
				    "the stand's natural frequency %.6g Hz is above %.2g x the "
				    "%.6g Hz sample rate: its ringing cannot be taken out "
				    "(sample at least %.6g Hz)", fn, STAND_FN_MAX_RATE_REL,
				    rate_hz, fn / STAND_FN_MAX_RATE_REL);
	if (!(z >= 0) || z > 2)
		return ad_error_set(err, AD_ERR_ARG,
				    "stand damping ratio %.6g: expected 0 .. 2", z);
	return 0;
}

int stand_compensate(const double *x, size_t n, double rate_hz,
		     const struct stand_model *m, double lowpass_hz, double *out,
		     double *lowpass_used_hz, struct ad_error *err)
{
	double fc, c1, c2, *ext;
	struct biquad b;
	size_t l;
	int rc;

	if ((rc = check_model(m, rate_hz, err)) != 0)
		return rc;
	fc = lowpass_hz > 0 ? lowpass_hz : stand_lowpass_default_hz(m->natural_frequency_hz,
								     rate_hz);
	if ((rc = check_lowpass(n, rate_hz, fc, err)) != 0)
		return rc;
	b = butter2(fc, rate_hz);
	l = pad_len(n, rate_hz, fc);
	ext = malloc((n + 2 * l) * sizeof(double));
	if (!ext)
		return ad_error_set(err, AD_ERR_NOMEM, "out of memory");
	filtfilt_padded(x, n, l, &b, ext);
	inverse_coeffs(m, rate_hz, &c1, &c2);
	for (size_t i = 0; i < n; i++) {
		const double *y = ext + l + i;	/* y[-1], y[0], y[1] exist: l >= 1 */
		out[i] = y[0] + c1 * (y[1] - y[-1]) + c2 * (y[1] - 2 * y[0] + y[-1]);
	}
	free(ext);
	if (lowpass_used_hz)
		*lowpass_used_hz = fc;
	return 0;
}

double stand_noise_gain(const struct stand_model *m, double lowpass_hz, double rate_hz)
{
	struct biquad b = butter2(lowpass_hz, rate_hz);
	double c1, c2, sum = 0, h = AD_PI / NOISE_GAIN_STEPS;

	inverse_coeffs(m, rate_hz, &c1, &c2);
	for (int k = 0; k <= NOISE_GAIN_STEPS; k++) {
		double th = k * h, wgt = (k == 0 || k == NOISE_GAIN_STEPS) ? 1 : (k % 2 ? 4 : 2);
		/* |H|^2 of the biquad at e^{i th} */
		double cr = cos(th), ci = -sin(th), c2r = cos(2 * th), c2i = -sin(2 * th);
		double nr = b.b0 + b.b1 * cr + b.b2 * c2r, ni = b.b1 * ci + b.b2 * c2i;
		double dr = 1 + b.a1 * cr + b.a2 * c2r, di = b.a1 * ci + b.a2 * c2i;
		double h2 = (nr * nr + ni * ni) / (dr * dr + di * di);
		/* G = 1 + c1 (e^{i th} - e^{-i th}) + c2 (2 cos th - 2) */
		double gr = 1 + c2 * (2 * cos(th) - 2), gi = 2 * c1 * sin(th);
		sum += wgt * h2 * h2 * (gr * gr + gi * gi);
	}
	return sqrt(sum * h / 3 / AD_PI);
}

/* ---- free decays ------------------------------------------------------- */

/* f_n, zeta and their standard errors from the NLS fit (the balance's
 * exact inversion, oscill_coefficients, with unit inertia). */
static int fit_from_decay(const struct oscill_result *r, struct stand_fit *fit,
			  struct ad_error *err)
{
	struct oscill_coeff_input in = { 0 };
	struct oscill_coeffs co;
	int rc;

	in.omega_d_rad_s = r->omega_d_rad_s;
	in.omega_d_stderr = r->omega_d_stderr_rad_s;
	in.damping_per_s = r->damping_per_s;
	in.damping_stderr = r->damping_stderr_per_s;
	in.cov_damping_omega = r->cov_damping_omega;
	in.inertia_kgm2 = 1;
	if ((rc = oscill_coefficients(&in, &co, err)) != 0)
		return rc;
	if (!(co.zeta > 0))
		return ad_error_set(err, AD_ERR_NUMERIC,
				    "the decay does not decay (damping %.4g 1/s)", co.damping_per_s);
	fit->model.natural_frequency_hz = co.natural_freq_hz;
	fit->model.damping_ratio = co.zeta;
	fit->natural_frequency_stderr_hz = co.natural_freq_stderr_hz;
	fit->damping_ratio_stderr = co.zeta_stderr;
	fit->damped_frequency_hz = r->omega_d_rad_s / (2 * AD_PI);
	fit->damping_per_s = r->damping_per_s;
	fit->amplitude_n = fabs(r->amplitude_rad);
	fit->snr_db = r->snr_db;
	fit->cycles = r->cycles;
	return 0;
}

/* Robust standard deviation (1.4826 MAD) of x[0..n) about med. */
static double robust_sigma(const double *x, size_t n, double med, double *tmp)
{
	for (size_t i = 0; i < n; i++)
		tmp[i] = fabs(x[i] - med);
	gsl_sort(tmp, 1, n);
	return MAD_TO_SIGMA * gsl_stats_median_from_sorted_data(tmp, 1, n);
}

int stand_tap_test(const double *x, size_t n, double rate_hz, struct stand_fit *fit,
		   struct ad_error *err)
{
	struct oscill_result r;
	double *tmp = NULL, med, sigma, big = -1;
	size_t ik = 0, last, end;
	int rc;

	memset(fit, 0, sizeof(*fit));
	if (n < TAP_MIN_SAMPLES || !(rate_hz > 0))
		return ad_error_set(err, AD_ERR_NUMERIC,
				    "tap test: %zu samples, need at least %d", n, TAP_MIN_SAMPLES);
	tmp = malloc(n * sizeof(double));
	if (!tmp)
		return ad_error_set(err, AD_ERR_NOMEM, "out of memory");
	memcpy(tmp, x, n * sizeof(double));
	gsl_sort(tmp, 1, n);
	med = gsl_stats_median_from_sorted_data(tmp, 1, n);
	for (size_t i = 0; i < n; i++)
		if (fabs(x[i] - med) > big) {
			big = fabs(x[i] - med);
			ik = i;
		}
	/* the noise: before the knock if there is enough of it, else the
	 * record's last quarter (where the decay has died out) */
	if (ik >= TAP_MIN_SAMPLES)
		sigma = robust_sigma(x, ik, med, tmp);
	else
		sigma = robust_sigma(x + n - n / 4, n / 4, med, tmp);
	free(tmp);
	for (last = n - 1; last > ik && !(fabs(x[last] - med) > TAP_END_SIGMA * sigma); last--)
		;
	end = last + (last - ik) / 4 + 1;
	if (end > n)
		end = n;
	if (end - ik < TAP_MIN_SAMPLES || !(big > TAP_END_SIGMA * sigma))
		return ad_error_set(err, AD_ERR_NUMERIC,
				    "tap test: no free decay found (the largest departure from "
				    "the record's median, %.4g N at %.4f s, lasts %zu samples "
				    "above %.0f x the %.3g N noise)", big, (double)ik / rate_hz,
				    last - ik, TAP_END_SIGMA, sigma);
	rc = oscill_analyse(x + ik, end - ik, rate_hz, NULL, &r, err);
	if (!rc)
		rc = fit_from_decay(&r, fit, err);
	oscill_result_free(&r);
	if (rc) {
		ad_error_prefix(err, "tap test at %.4f s", (double)ik / rate_hz);
		return rc;
	}
	fit->start = ik;
	fit->end = end;
	return 0;
}

/*
 * Period-long blocks of the ringing r from i0 to i1 (at most max_blocks):
 * env[k] the rms of block k. The decay to fit is the longest stretch of
 * blocks that starts at a local maximum, stays above RING_FLOOR_K times
 * the noise floor and never rises again by more than RING_REEXCITE over
 * its running minimum (a later corner of the curve re-excites the stand:
 * a fit across it mixes two decays). *b0, *b1: the stretch's blocks.
 */
static void ring_stretch(const double *env, size_t nb, double floor_rms, size_t *b0,
			 size_t *b1)
{
	size_t s = 0, best0 = 0, best1 = 0;
	double m = env[0];

	for (size_t k = 1; k <= nb; k++) {
		int live = k < nb && env[k] > RING_FLOOR_K * floor_rms;
		if (live && env[k] >= m && m == env[s]) {
			s = k;	/* still rising: the stretch starts at its maximum */
			m = env[k];
			continue;
		}
		if (!live || env[k] > RING_REEXCITE * m) {
			if (k - s > best1 - best0) {
				best0 = s;
				best1 = k;
			}
			s = k;
			m = k < nb ? env[k] : 0;
			continue;
		}
		m = env[k] < m ? env[k] : m;
	}
	*b0 = best0;
	*b1 = best1;
}

/*
 * The ringing alone over what stand_ring_damping looks at: c minus its
 * zero-phase low-pass at RING_RESIDUAL_REL x fd, computed on
 * [*lo, hi) only (the decay's nb periods from i_start, the quiet stretch
 * of as many samples before i_quiet, each with the filter's margin), and
 * env[k] the rms of period k from i_start, *floor_rms that of the quiet
 * stretch (0 without one). *res (malloc'd) holds samples *lo .. hi.
 */
static int ring_envelope(const double *c, size_t n, double rate_hz, double fd, size_t i_start,
			 size_t per, size_t nb, size_t i_quiet, double **res, size_t *lo,
			 double *env, double *floor_rms, struct ad_error *err)
{
	size_t len = nb * per, pad = pad_len(n, rate_hz, RING_RESIDUAL_REL * fd) + per;
	size_t q0 = i_quiet > len ? i_quiet - len : 0, first = q0 < i_start ? q0 : i_start;
	size_t hi = i_start + len + pad < n ? i_start + len + pad : n, m;
	double *r;
	int rc;

	*lo = first > pad ? first - pad : 0;
	m = hi - *lo;
	r = *res = malloc(m * sizeof(double));
	if (!r)
		return ad_error_set(err, AD_ERR_NOMEM, "out of memory");
	memcpy(r, c + *lo, m * sizeof(double));
	if ((rc = stand_lowpass(r, m, rate_hz, RING_RESIDUAL_REL * fd, err)) != 0)
		return rc;
	for (size_t i = 0; i < m; i++)
		r[i] = c[*lo + i] - r[i];
	for (size_t k = 0; k < nb; k++) {
		double ss = 0;
		for (size_t i = i_start + k * per; i < i_start + (k + 1) * per; i++)
			ss += r[i - *lo] * r[i - *lo];
		env[k] = sqrt(ss / (double)per);
	}
	*floor_rms = 0;
	if (i_quiet >= q0 + 2 * per) {
		double ss = 0;
		size_t a = q0 == 0 ? per : q0;	/* past the record's start */
		for (size_t i = a; i < i_quiet; i++)
			ss += r[i - *lo] * r[i - *lo];
		*floor_rms = sqrt(ss / (double)(i_quiet - a));
	}
	return 0;
}

int stand_ring_damping(const double *c, size_t n, double rate_hz, double damped_hz,
		       size_t i_start, size_t i_end, size_t i_quiet, struct stand_fit *fit,
		       struct ad_error *err)
{
	struct oscill_opts o = { 0 };
	struct oscill_result r;
	double *res = NULL, *env = NULL, floor_rms = 0;
	size_t per, nb, b0, b1, lo = 0, max_n = (size_t)(STAND_RING_MAX_S * rate_hz);
	int rc;

	memset(fit, 0, sizeof(*fit));
	if (i_end > n)
		i_end = n;
	if (i_end > i_start + max_n)
		i_end = i_start + max_n;
	per = damped_hz > 0 ? (size_t)lround(rate_hz / damped_hz) : 0;
	if (per < 4 || i_start >= i_end || (i_end - i_start) / per < RING_MIN_BLOCKS)
		return ad_error_set(err, AD_ERR_NUMERIC,
				    "ringing at %.4g Hz: too short a record after ignition to "
				    "see it decay", damped_hz);
	nb = (i_end - i_start) / per;
	env = malloc(nb * sizeof(double));
	if (!env)
		return ad_error_set(err, AD_ERR_NOMEM, "out of memory");
	rc = ring_envelope(c, n, rate_hz, damped_hz, i_start, per, nb, i_quiet, &res, &lo, env,
			   &floor_rms, err);
	if (rc)
		goto out;
	ring_stretch(env, nb, floor_rms, &b0, &b1);
	if (b1 - b0 < RING_MIN_BLOCKS) {
		rc = ad_error_set(err, AD_ERR_NUMERIC,
				  "ringing at %.4g Hz: no decay of %d cycles above the noise",
				  damped_hz, RING_MIN_BLOCKS);
		goto out;
	}
	o.fmin_hz = (1 - RING_BAND_REL) * damped_hz;
	o.fmax_hz = (1 + RING_BAND_REL) * damped_hz;
	rc = oscill_analyse(res + (i_start - lo) + b0 * per, (b1 - b0) * per, rate_hz, &o, &r, err);
	if (!rc)
		rc = fit_from_decay(&r, fit, err);
	if (!rc && fabs(fit->damped_frequency_hz - damped_hz) > RING_BAND_REL * damped_hz)
		rc = ad_error_set(err, AD_ERR_NUMERIC, "the decay fitted is at %.4g Hz",
				  fit->damped_frequency_hz);
	if (!rc && !(fit->snr_db >= RING_MIN_SNR_DB))
		rc = ad_error_set(err, AD_ERR_NUMERIC,
				  "its decay stands only %.1f dB over the noise and the curve's "
				  "own content (at least %.0f dB)", fit->snr_db, RING_MIN_SNR_DB);
	oscill_result_free(&r);
	if (rc) {
		ad_error_prefix(err, "ringing at %.4g Hz", damped_hz);
		goto out;
	}
	fit->start = i_start + b0 * per;
	fit->end = i_start + b1 * per;
out:
	free(res);
	free(env);
	return rc;
}
