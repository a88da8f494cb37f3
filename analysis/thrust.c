/*
 * thrust.c - reduction of a static-test force record (docs/analysis.md
 * states every definition and its source; reference/static-test.md is
 * the summary of the certifying bodies' rules).
 *
 * Order of the steps in thrust_analyse():
 *   1. coarse burn detection on the raw record (to place the windows);
 *   2. tare: MAD-trimmed mean of the pre-ignition window;
 *   3. optional linear drift through the pre and post windows;
 *   4. optional mass-loss correction (vertical stand);
 *   5. stand ringing frequency (FFTW) on the corrected, unfiltered record;
 *   6. optional zero-phase filter;
 *   7. 5 %-of-peak burn window, impulses, averages, class, designation,
 *      Isp, uncertainty.
 */
#include "analysis/thrust.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_statistics_double.h>

#include "analysis/spectrum.h"
#include "common/log.h"
#include "common/util.h"

/* Samples outside median +- 3.5 sigma (sigma = 1.4826 MAD) are outliers:
 * Iglewicz & Hoaglin, "How to Detect and Handle Outliers" (1993). */
#define TARE_MAD_CUT 3.5
#define MAD_TO_SIGMA 1.4826
/* Fewest samples for a tare or post-burn level. */
#define LEVEL_MIN_SAMPLES 8
/* Gap left between a level window and the burn (rise, ring-down). */
#define WINDOW_GUARD_S 0.05
#define WINDOW_GUARD_SAMPLES 10
/* Ringing search (find_ringing() explains the method): residual of a
 * 0.07 s moving median (one period of the lowest frequency searched),
 * 15 Hz .. 0.45 fs, on 0.5 s centred on the ignition. */
#define RING_SMOOTH_S 0.07
#define RING_FMIN_HZ 15.0
#define RING_SEGMENT_S 0.5
#define RING_MIN_SAMPLES 64
/* Spectral smoothing: +-1 % of the frequency (the half-power half-width
 * of a zeta = 0.01 resonance), at least one unpadded bin. */
#define RING_SMOOTH_REL 0.01
/* Local floor: the flanks out to +-50 % of the candidate's frequency. */
#define RING_FLANK_REL 0.5
/* A resonance stands over its local floor by at least this (power dB);
 * the curve shape's ripple and noise maxima stay below (measured: see
 * docs/analysis.md). */
#define RING_MIN_PROMINENCE_DB 10.0
/* ... over the band's median (the noise), power dB, and at least 0.002 %
 * of the peak thrust (a noise-free curve has no ringing). */
#define RING_MIN_SNR_DB 10.0
#define RING_MIN_REL_AMPLITUDE 2e-5
#define RING_MAX_CANDIDATES 64
/* A peak narrower (half-power width) than 10 % of its frequency plus
 * three unpadded bins (the Hann main lobe and the smoothing) is refined
 * on the raw spectrum. */
#define RING_NARROW_REL 0.1
#define RING_NARROW_BINS 3
/* A broad peak's model fit uses at most this many spectrum points. */
#define RING_FIT_POINTS 120
/* A tone as strong before ignition as after it is hum, not ringing. */
#define RING_HUM_RATIO 0.5
/* ... and a candidate within 5 % of the hum's frequency of its 2nd or
 * 3rd harmonic is that harmonic or the moving median's intermodulation
 * of the hum with the thrust's ramps (seen at 102 Hz on the K550W with
 * 50 Hz hum, no stand). */
#define RING_HUM_HARMONIC_REL 0.05
#define RING_HUM_MAX_HARMONIC 3
/* The segment is centred on the ignition, so that the Hann window's
 * largest weights fall where the ring is largest (a segment starting at
 * the ignition would weight the ring by ~0; a rectangular window leaks
 * mains hum into side peaks). */
#define RING_WINDOW SPECTRUM_HANN
/* Sampling counts as uniform when every step is within 10 % of the mean
 * step: a logger's rounded time stamps (12 or 13 ms at 80 Hz) are the
 * same uniform sampling, and the spectrum and the filters work on the
 * sample index. */
#define UNIFORM_TOL 0.10
/* Steps sampled for the median sample interval. */
#define DT_SAMPLE_MAX 65536
/* Crossings of the 5 % threshold need this many samples above it. */
#define SPIKE_RUN 3
/* Fixed-point iterations of the mass-loss correction (converges in 2-3). */
#define MASS_LOSS_ITERATIONS 5

void thrust_options_default(struct thrust_options *o)
{
	memset(o, 0, sizeof(*o));
	o->delay_s = THRUST_DELAY_UNKNOWN;
	o->filter_kind = THRUST_FILTER_NONE;
	o->prop_mass_kg = 0;
}

/* ---- small numeric helpers ------------------------------------------- */

/* k-th smallest of a[0..n) (a is reordered), Hoare's quickselect. */

/* Median of a[0..n) (reorders a): GSL's quickselect. */
static double median_inplace(double *a, size_t n)
{
	return gsl_stats_median(a, 1, n);
}

struct level {
	double mean;	/* trimmed mean */
	double sigma;	/* standard deviation of the kept samples */
	double u_mean;	/* sigma / sqrt(kept) */
	double t_mid;	/* mean time of the window */
	size_t n, kept;
};

/*
 * Robust level of f over [i0, i1): the mean of the samples within
 * TARE_MAD_CUT robust sigmas of the median. A single spike (or a few)
 * cannot move it; for Gaussian noise it keeps > 99.9 % of the samples,
 * so its uncertainty is that of the plain mean, sigma / sqrt(N).
 */
static int robust_level(const double *t, const double *f, size_t i0, size_t i1,
			struct level *lv)
{
	size_t n = i1 - i0, kept = 0;
	double *tmp = malloc(n * sizeof(double)), med, mad, cut, sum = 0, sum2 = 0;

	if (!tmp)
		return AD_ERR_NOMEM;
	memcpy(tmp, f + i0, n * sizeof(double));
	med = median_inplace(tmp, n);
	for (size_t i = 0; i < n; i++)
		tmp[i] = fabs(f[i0 + i] - med);
	mad = median_inplace(tmp, n);
	cut = TARE_MAD_CUT * MAD_TO_SIGMA * mad;
	for (size_t i = i0; i < i1; i++)
		if (fabs(f[i] - med) <= cut) {
			sum += f[i];
			kept++;
		}
	lv->mean = sum / (double)kept;
	for (size_t i = i0; i < i1; i++)
		if (fabs(f[i] - med) <= cut)
			sum2 += (f[i] - lv->mean) * (f[i] - lv->mean);
	lv->sigma = kept > 1 ? sqrt(sum2 / (double)(kept - 1)) : 0.0;
	lv->u_mean = lv->sigma / sqrt((double)kept);
	lv->t_mid = 0.5 * (t[i0] + t[i1 - 1]);
	lv->n = n;
	lv->kept = kept;
	free(tmp);
	return 0;
}

/* Trapezoid area of segment (i-1, i) clipped to [a, b]. */
static double segment_area(const double *t, const double *f, size_t i, double a,
			   double b)
{
	double t0 = t[i - 1], t1 = t[i];
	double lo = a > t0 ? a : t0, hi = b < t1 ? b : t1, s;

	if (hi <= lo)
		return 0.0;
	s = (f[i] - f[i - 1]) / (t1 - t0);
	return 0.5 * (2 * f[i - 1] + s * (lo - t0 + hi - t0)) * (hi - lo);
}

double thrust_integrate(const double *t_s, const double *f_n, size_t n,
			double a_s, double b_s)
{
	double sum = 0;
	size_t i;

	if (n < 2 || !(b_s > a_s))
		return 0.0;
	/* skip to the first segment that reaches a_s */
	{
		size_t lo = 0, hi = n;
		while (lo < hi) {
			size_t mid = lo + (hi - lo) / 2;
			if (t_s[mid] < a_s)
				lo = mid + 1;
			else
				hi = mid;
		}
		i = lo > 0 ? lo : 1;
	}
	for (; i < n && t_s[i - 1] < b_s; i++)
		sum += segment_area(t_s, f_n, i, a_s, b_s);
	return sum;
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

/*
 * The 5 % window with crossings that must be followed (ignition) or
 * preceded (burnout) by min_run samples above the threshold, so that an
 * isolated glitch of one or two samples in the pre-ignition noise is not
 * taken for the ignition. min_run 1 is the plain rule.
 */
static int burn_window(const double *t_s, const double *f_n, size_t n, double fraction,
		       size_t min_run, double *ignition_s, double *burnout_s,
		       double *window_impulse_ns, double *peak_n, double *peak_time_s)
{
	size_t ipk = 0, i, j;
	double peak, thr, ign, bo;

	if (n < 2)
		return AD_ERR_NUMERIC;
	for (i = 1; i < n; i++)
		if (f_n[i] > f_n[ipk])
			ipk = i;
	peak = f_n[ipk];
	if (!(peak > 0))
		return AD_ERR_NUMERIC;
	thr = fraction * peak;
	if (min_run < 1)
		min_run = 1;
	/* first rise above the threshold (the peak's run always qualifies) */
	for (i = 0; i < ipk && !(f_n[i] > thr && run_above(f_n, n, i, min_run, thr)); i++)
		;
	while (i == ipk && i > 0 && f_n[i - 1] > thr)
		i--;	/* the peak's own run, shorter than min_run: its start */
	ign = i == 0 ? t_s[0] : cross_time(t_s, f_n, i, thr);
	/* last fall below it */
	for (j = n - 1; j > ipk &&
	     !(f_n[j] > thr && run_above(f_n, n, j + 1 >= min_run ? j + 1 - min_run : 0,
					 min_run, thr));
	     j--)
		;
	if (j == ipk)
		while (j + 1 < n && f_n[j + 1] > thr)
			j++;
	bo = j == n - 1 ? t_s[n - 1] : cross_time(t_s, f_n, j + 1, thr);
	if (ignition_s)
		*ignition_s = ign;
	if (burnout_s)
		*burnout_s = bo;
	if (window_impulse_ns)
		*window_impulse_ns = thrust_integrate(t_s, f_n, n, ign, bo);
	if (peak_n)
		*peak_n = peak;
	if (peak_time_s)
		*peak_time_s = t_s[ipk];
	return 0;
}

int thrust_burn_window(const double *t_s, const double *f_n, size_t n,
		       double fraction, double *ignition_s, double *burnout_s,
		       double *window_impulse_ns, double *peak_n, double *peak_time_s)
{
	return burn_window(t_s, f_n, n, fraction, 1, ignition_s, burnout_s,
			   window_impulse_ns, peak_n, peak_time_s);
}

/* ---- class and designation -------------------------------------------- */

int thrust_impulse_class(double impulse_ns, char *buf, size_t size,
			 double *lower, double *upper)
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

void thrust_designation(const char *klass, double average_thrust_n, double delay_s,
			char *buf, size_t size)
{
	/* Average thrust rounded half away from zero (64.5 N -> 65). */
	long avg = lround(average_thrust_n);

	if (delay_s == THRUST_DELAY_PLUGGED)
		snprintf(buf, size, "%s%ld-P", klass, avg);
	else if (delay_s >= 0)
		snprintf(buf, size, "%s%ld-%ld", klass, avg, lround(delay_s));
	else
		snprintf(buf, size, "%s%ld", klass, avg);
}

/* ---- ringing ---------------------------------------------------------- */

/*
 * Residual of x[i0..i1) about its centred moving median of w samples
 * (shorter at the record's ends). A median follows steps and ramps
 * exactly (a moving average would smear the ignition edge into a
 * broadband residual) and ignores an oscillation whose period is shorter
 * than the window. The window is kept sorted: each step removes the
 * outgoing sample and inserts the incoming one by binary search and
 * memmove, O(w) per sample.
 */
static size_t sorted_find(const double *a, size_t n, double v)
{
	size_t lo = 0, hi = n;

	while (lo < hi) {
		size_t mid = lo + (hi - lo) / 2;
		if (a[mid] < v)
			lo = mid + 1;
		else
			hi = mid;
	}
	return lo;
}

static int moving_median_residual(const double *x, size_t n, size_t i0, size_t i1,
				  size_t w, double *out)
{
	size_t h = w / 2, a = i0 >= h ? i0 - h : 0, b = a, cnt = 0;
	double *win = malloc((2 * h + 1) * sizeof(double));

	if (!win)
		return AD_ERR_NOMEM;
	for (size_t i = i0; i < i1; i++) {
		size_t na = i >= h ? i - h : 0, nb = i + h + 1 < n ? i + h + 1 : n;
		while (a < na) {	/* drop x[a] */
			size_t k = sorted_find(win, cnt, x[a]);
			memmove(win + k, win + k + 1, (cnt - k - 1) * sizeof(double));
			cnt--;
			a++;
		}
		while (b < nb) {	/* add x[b] */
			size_t k = sorted_find(win, cnt, x[b]);
			memmove(win + k + 1, win + k, (cnt - k) * sizeof(double));
			win[k] = x[b];
			cnt++;
			b++;
		}
		out[i - i0] = x[i] - (cnt % 2 ? win[cnt / 2]
					     : 0.5 * (win[cnt / 2 - 1] + win[cnt / 2]));
	}
	free(win);
	return 0;
}

/*
 * The stand's ringing. A structural resonance is the stand's transfer
 * function H(f) = 1 / (1 - (f/fn)^2 + 2 i zeta f/fn) multiplying the
 * spectrum of the thrust: in the record it is a hump of height up to
 * 1 / (2 zeta) over the continuum that the thrust's own shape leaves
 * (the corners of the curve: a smooth power law falling as ~1/f^2), with
 * a half-power width of 2 zeta fn. What the moving median leaves of the
 * curve's shape is that continuum, broadband: its largest values lie at
 * the band's low edge, not in a peak. So the detector
 *
 *   1. takes the power spectrum of the residual (corrected force minus
 *      its 0.07 s moving median) on 0.5 s centred on the ignition, and
 *      smooths it over +-RING_SMOOTH_REL of each frequency (at least one
 *      unpadded bin): a window adapted to the band, narrow enough for a
 *      zeta = 0.01 peak (half-width zeta f), wide enough to average out
 *      the random ripple of noise and of the curve's interfering corners;
 *   2. takes each local maximum of the smoothed spectrum that has a
 *      half-power point on both sides inside the band (a peak, not a
 *      slope) and compares it with the local floor: the medians of the
 *      flanks from RING_FLANK_REL of the frequency to beyond twice the
 *      peak's half-power half-width on each side, combined geometrically
 *      (the floor of a power-law continuum at the peak). The prominence
 *      (peak / floor) must reach RING_MIN_PROMINENCE_DB, the peak must
 *      stand RING_MIN_SNR_DB over the band's median (the noise) and be at
 *      least RING_MIN_REL_AMPLITUDE of the peak thrust;
 *   3. the most prominent such peak that is not persistent wins: a tone
 *      as strong before the ignition as after it is mains hum, and a
 *      peak at its 2nd or 3rd harmonic is excluded with it;
 *   4. the frequency: for a narrow peak the maximum of the raw spectrum
 *      divided by the power-law floor through the two flanks (removes
 *      the continuum's slope, which pulls a peak down: -1.6 % at 30 Hz),
 *      refined by a parabola through the log of three bins; for a broad
 *      one the stand's |H|^2 over a power-law floor fitted to the
 *      smoothed spectrum (ring_fit_broad).
 *
 * Returns NAN when nothing qualifies; -v (ad_info) says why.
 */
struct ring_cand {
	size_t k, kl, kr;	/* bin, half-power bins */
	double prom, snr, floor_lo, floor_hi, f_lo_c, f_hi_c;
	double f_est;		/* refined frequency */
	int hum;		/* persistent: as strong before ignition */
};

/*
 * Step 4: the frequency, the maximum inside the half-power band of the
 * power spectrum p (smoothed, or raw for a narrow peak) over the
 * power-law floor through the two flanks' medians, refined by a parabola
 * through the logs of three bins (Gaussian interpolation).
 */
/*
 * Step 4 for a broad peak: the smoothed spectrum around it fitted, in
 * logs, by the stand's own shape over a power-law floor,
 *   log S(f) = c + alpha log f - log((1 - r^2)^2 + (2 zeta r)^2),  r = f / fn,
 * (c, alpha) by linear least squares for each (fn, zeta) of a grid: fn
 * across the half-power band in steps of 0.05 % of f, zeta from 0.01 to
 * 0.25 in 24 geometric steps. The data: twice the half-power band, at
 * most RING_FIT_POINTS points. Returns the damped frequency
 * fn sqrt(1 - zeta^2) of the best fit. On the sim's G80T behind zeta =
 * 0.1 stands it is within 0.3-0.9 % where the floor-divided maximum
 * (ring_refine) was 0.3-2 % off (one case 2.4 %; docs/analysis.md).
 */
static double ring_fit_broad(const struct ring_cand *cd, const double *sf, const double *sm,
			     size_t k_lo, size_t k_hi)
{
	size_t a = cd->kl > k_lo + (cd->k - cd->kl) ? cd->kl - (cd->k - cd->kl) : k_lo;
	size_t b = cd->kr + (cd->kr - cd->k) < k_hi ? cd->kr + (cd->kr - cd->k) : k_hi;
	size_t stride = (b - a) / RING_FIT_POINTS + 1, np = 0;
	double x[RING_FIT_POINTS + 2], y[RING_FIT_POINTS + 2], f[RING_FIT_POINTS + 2];
	double best = INFINITY, best_fd = sf[cd->k];

	for (size_t j = a; j <= b && np < RING_FIT_POINTS + 2; j += stride) {
		f[np] = sf[j];
		x[np] = log(sf[j]);
		y[np] = log(sm[j]);
		np++;
	}
	if (np < 5)
		return best_fd;
	for (int iz = 0; iz < 24; iz++) {
		double zeta = 0.01 * pow(25.0, iz / 23.0);
		for (double fn = sf[cd->kl]; fn <= sf[cd->kr]; fn += 5e-4 * sf[cd->k]) {
			double sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0, n = (double)np, den, al, c0, ss;
			for (size_t q = 0; q < np; q++) {
				double r = f[q] / fn, m = (1 - r * r) * (1 - r * r) + 4 * zeta * zeta * r * r;
				double v = y[q] + log(m);	/* = c + alpha x */
				sx += x[q];
				sy += v;
				sxx += x[q] * x[q];
				sxy += x[q] * v;
				syy += v * v;
			}
			den = n * sxx - sx * sx;
			if (!(den > 0))
				continue;
			al = (n * sxy - sx * sy) / den;
			c0 = (sy - al * sx) / n;
			ss = syy - c0 * sy - al * sxy;	/* residual sum of squares */
			if (ss < best) {
				best = ss;
				best_fd = fn * sqrt(1 - zeta * zeta);
			}
		}
	}
	return best_fd;
}

static double ring_refine(const struct ring_cand *cd, const double *sf, const double *p,
			  double bin_hz)
{
	double alpha = log(cd->floor_hi / cd->floor_lo) / log(cd->f_hi_c / cd->f_lo_c);
	double best = -INFINITY;
	size_t kb = cd->k;

	for (size_t j = cd->kl; j <= cd->kr; j++) {
		double v = log(p[j]) - alpha * log(sf[j]);
		if (v > best) {
			best = v;
			kb = j;
		}
	}
	if (kb > cd->kl && kb < cd->kr) {
		double la = log(p[kb - 1]) - alpha * log(sf[kb - 1]);
		double lc = log(p[kb + 1]) - alpha * log(sf[kb + 1]);
		double den = la - 2 * best + lc, d = den < 0 ? 0.5 * (la - lc) / den : 0;
		if (d > 0.5)
			d = 0.5;
		if (d < -0.5)
			d = -0.5;
		return ((double)kb + d) * bin_hz;
	}
	return sf[kb];
}

static int cand_cmp(const void *a, const void *b)
{
	const struct ring_cand *x = a, *y = b;
	return (x->prom < y->prom) - (x->prom > y->prom);
}

/* Median of s[a..b] (inclusive) using tmp. */
static double range_median(const double *s, size_t a, size_t b, double *tmp)
{
	memcpy(tmp, s + a, (b - a + 1) * sizeof(double));
	return median_inplace(tmp, b - a + 1);
}

/* Smoothing half-width in bins at bin k of a transform padded pad times. */
static size_t ring_smooth_bins(size_t k, unsigned pad)
{
	size_t m = (size_t)(RING_SMOOTH_REL * (double)k);
	return m > pad ? m : pad;
}

static double find_ringing(const double *c, size_t n, double rate, double peak_n,
			   size_t i_ign, size_t pre_end, double *snr_db, double *amp,
			   struct ad_error *err)
{
	size_t w = (size_t)(RING_SMOOTH_S * rate) | 1, seg_n, pre_n, nb = 0;
	size_t half = (size_t)(0.5 * RING_SEGMENT_S * rate);
	size_t i0 = i_ign > half ? i_ign - half : 0, i1 = i_ign + half;
	double *seg = NULL, *pre = NULL, f_hi = 0.45 * rate, result = NAN;
	double *sf = NULL, *sa = NULL, *cum = NULL, *pw = NULL, *sm = NULL, *tmp = NULL;
	struct ring_cand *cand = NULL;
	size_t n_cand = 0, k_lo, k_hi;
	double noise_med, bin_hz;
	unsigned pad;

	if (i1 > n)
		i1 = n;
	seg_n = i1 - i0;
	if (seg_n < RING_MIN_SAMPLES || w < 5 || f_hi <= RING_FMIN_HZ * 1.5)
		return NAN;
	pre_n = pre_end;
	if (pre_n > seg_n)
		pre_n = seg_n;
	seg = malloc(seg_n * sizeof(double));
	pre = pre_n ? malloc(pre_n * sizeof(double)) : NULL;
	if (!seg || (pre_n && !pre))
		goto cleanup;
	if (moving_median_residual(c, n, i0, i1, w, seg) != 0)
		goto cleanup;
	if (pre_n >= RING_MIN_SAMPLES) {
		if (moving_median_residual(c, n, pre_end - pre_n, pre_end, w, pre) != 0)
			goto cleanup;
	} else {
		pre_n = 0;
	}
	pad = seg_n < 65536 ? 4 : 1;
	if (spectrum_amplitude(seg, seg_n, rate, RING_WINDOW, pad, &sf, &sa, &nb, NULL) != 0)
		goto cleanup;
	bin_hz = sf[1] - sf[0];
	k_lo = (size_t)ceil(RING_FMIN_HZ / bin_hz);
	k_hi = (size_t)floor(f_hi / bin_hz);
	if (k_hi >= nb)
		k_hi = nb - 1;
	if (k_hi < k_lo + 8 * pad)
		goto cleanup;
	cum = malloc((nb + 1) * sizeof(double));
	pw = malloc(nb * sizeof(double));
	sm = malloc(nb * sizeof(double));
	tmp = malloc(nb * sizeof(double));
	cand = malloc(RING_MAX_CANDIDATES * sizeof(*cand));
	if (!cum || !pw || !sm || !tmp || !cand)
		goto cleanup;
	/* 1. power, smoothed over +-max(pad, RING_SMOOTH_REL k) bins (prefix sums) */
	cum[0] = 0;
	for (size_t k = 0; k < nb; k++) {
		pw[k] = sa[k] * sa[k];
		cum[k + 1] = cum[k] + pw[k];
	}
	for (size_t k = 0; k < nb; k++) {
		size_t m = ring_smooth_bins(k, pad);
		size_t a = k > m ? k - m : 0, b = k + m + 1 < nb ? k + m + 1 : nb;
		sm[k] = (cum[b] - cum[a]) / (double)(b - a);
	}
	noise_med = range_median(sm, k_lo, k_hi, tmp);
	/* 2. local maxima over their own smoothing half-width */
	for (size_t k = k_lo + 1; k < k_hi; k++) {
		size_t m = ring_smooth_bins(k, pad), a = k > m ? k - m : 0;
		size_t b = k + m < nb ? k + m : nb - 1, kl, kr, g, fl;
		int is_max = sm[k] > sm[k - 1];
		struct ring_cand cd;
		for (size_t j = a; is_max && j <= b; j++)
			if (sm[j] > sm[k])
				is_max = 0;
		if (!is_max)
			continue;
		if (sm[k] < pow(10, RING_MIN_SNR_DB / 10) * noise_med)
			continue;	/* noise: not even a candidate */
		for (kl = k; kl > k_lo && sm[kl] > 0.5 * sm[k]; kl--)
			;
		for (kr = k; kr < k_hi && sm[kr] > 0.5 * sm[k]; kr++)
			;
		if (sm[kl] > 0.5 * sm[k] || sm[kr] > 0.5 * sm[k]) {
			ad_info(err, "ringing: %.4g Hz has no half-power point inside the band "
				"(a slope, not a peak)", sf[k]);
			continue;
		}
		/* flanks: beyond twice the half-power half-width, out to
		 * RING_FLANK_REL of the frequency */
		g = 2 * ((k - kl) > (kr - k) ? (k - kl) : (kr - k)) + m;
		fl = (size_t)(RING_FLANK_REL * (double)k);
		if (fl < g + 4 * pad)
			fl = g + 4 * pad;
		if (k < k_lo + g + 2 * pad || k + g + 2 * pad > k_hi) {
			ad_info(err, "ringing: %.4g Hz is too close to the band's edge to see "
				"its floor", sf[k]);
			continue;
		}
		{
			size_t la = k > fl && k - fl > k_lo ? k - fl : k_lo, lb = k - g;
			size_t ha = k + g, hb = k + fl < k_hi ? k + fl : k_hi;
			cd.k = k;
			cd.kl = kl;
			cd.kr = kr;
			cd.floor_lo = range_median(sm, la, lb, tmp);
			cd.floor_hi = range_median(sm, ha, hb, tmp);
			cd.f_lo_c = 0.5 * (sf[la] + sf[lb]);
			cd.f_hi_c = 0.5 * (sf[ha] + sf[hb]);
		}
		cd.prom = 10 * log10(sm[k] / sqrt(cd.floor_lo * cd.floor_hi));
		cd.snr = 10 * log10(sm[k] / noise_med);
		if (cd.prom < RING_MIN_PROMINENCE_DB) {
			ad_info(err, "ringing: %.4g Hz stands %.1f dB over its local floor, "
				"below %.0f dB (a ripple of the curve's shape or noise)",
				sf[k], cd.prom, RING_MIN_PROMINENCE_DB);
			continue;
		}
		if (n_cand < RING_MAX_CANDIDATES)
			cand[n_cand++] = cd;
	}
	qsort(cand, n_cand, sizeof(*cand), cand_cmp);
	/* 3. first pass: each candidate's frequency and whether it is hum */
	for (size_t q = 0; q < n_cand; q++) {
		struct ring_cand *cd = &cand[q];
		/* a narrow peak (zeta below ~0.05): the unsmoothed spectrum
		 * (the same floor removed) is more exact; the smoothing would
		 * widen it and shift it down the floor's slope. A broad one: the
		 * model fit (the only costly step, so only for broad peaks) */
		if ((double)(cd->kr - cd->kl) * bin_hz <=
		    RING_NARROW_REL * sf[cd->k] + RING_NARROW_BINS * pad * bin_hz)
			cd->f_est = ring_refine(cd, sf, pw, bin_hz);
		else
			cd->f_est = ring_fit_broad(cd, sf, sm, k_lo, k_hi);
		cd->hum = 0;
		if (pre_n > 0) {
			/* the tone's amplitude after the ignition (the segment's
			 * second half) against the same length before it, with a
			 * rectangular window, which weights the ring's start fully */
			size_t post0 = i_ign - i0, post_n = seg_n - post0;
			size_t pn = pre_n < post_n ? pre_n : post_n;
			double ap = spectrum_tone_amplitude(pre + pre_n - pn, pn, rate, cd->f_est,
							    SPECTRUM_RECT);
			double as = spectrum_tone_amplitude(seg + post0, post_n, rate, cd->f_est,
							    SPECTRUM_RECT);
			if (ap >= RING_HUM_RATIO * as) {
				ad_info(err, "ringing: %.4g Hz is as strong before ignition (%.3g N) "
					"as after (%.3g N): hum, excluded", cd->f_est, ap, as);
				cd->hum = 1;
			}
		}
	}
	/* second pass: the most prominent candidate that is neither hum nor
	 * near a harmonic of a hum (the mains' harmonics, and what the
	 * moving median makes of the hum riding on the thrust's ramps, which
	 * exists only after ignition) */
	for (size_t q = 0; q < n_cand; q++) {
		struct ring_cand *cd = &cand[q];
		double a_est = sqrt(sm[cd->k]);
		int near_harm = 0;
		if (cd->hum)
			continue;
		for (size_t j = 0; j < n_cand && !near_harm; j++) {
			double r;
			if (!cand[j].hum || cand[j].f_est >= cd->f_est)
				continue;
			r = cd->f_est / cand[j].f_est;
			if (r > 1.5 && round(r) <= RING_HUM_MAX_HARMONIC &&
			    fabs(cd->f_est - round(r) * cand[j].f_est) <=
				    RING_HUM_HARMONIC_REL * cand[j].f_est) {
				ad_info(err, "ringing: %.4g Hz is near harmonic %.0f of the hum at "
					"%.4g Hz, excluded", cd->f_est, round(r), cand[j].f_est);
				near_harm = 1;
			}
		}
		if (near_harm)
			continue;
		if (a_est < RING_MIN_REL_AMPLITUDE * peak_n) {
			ad_info(err, "ringing: %.4g Hz (%.3g N) is below %.2g %% of the peak thrust",
				cd->f_est, a_est, 100 * RING_MIN_REL_AMPLITUDE);
			continue;
		}
		ad_info(err, "ringing: %.4g Hz, %.1f dB over its local floor, %.1f dB over the "
			"noise", cd->f_est, cd->prom, cd->snr);
		result = cd->f_est;
		if (snr_db)
			*snr_db = cd->snr;
		if (amp)
			*amp = a_est;
		break;
	}
	if (isnan(result) && n_cand == 0)
		ad_info(err, "ringing: no peak stands out of its neighbourhood");
cleanup:
	free(seg);
	free(pre);
	free(sf);
	free(sa);
	free(cum);
	free(pw);
	free(sm);
	free(tmp);
	free(cand);
	return result;
}

/* ---- the analysis -------------------------------------------------------- */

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

/*
 * Start and end of the motor's thrust: the last zero crossing before the
 * ignition and the first one after burnout (interpolated), or the ends of
 * the record. The total impulse is the integral between them: the whole
 * curve, without the noise and residual offset of the rest of the record.
 */
static void thrust_region(const double *t, const double *c, size_t n, double ign,
			  double bo, double *start, double *end)
{
	size_t i = lower_index(t, n, ign), j = lower_index(t, n, bo);

	if (i >= n)
		i = n - 1;
	while (i > 0 && c[i - 1] > 0)
		i--;
	*start = i == 0 ? t[0] : cross_time(t, c, i, 0.0);
	if (*start > ign)
		*start = ign;
	while (j < n && c[j] > 0)
		j++;
	*end = j >= n ? t[n - 1] : cross_time(t, c, j, 0.0);
	if (*end < bo)
		*end = bo;
}

int thrust_analyse(const double *t_s, const double *f_n, size_t n,
		   const struct thrust_options *o, struct thrust_result *r,
		   double *corrected_n, struct ad_error *err)
{
	double *c = NULL, *raw_c = NULL, *dts = NULL, *tmp = NULL;
	double dt, thr_c, fmax_raw, base_lo, tare_t = 0, slope = 0;
	double guard, ign, bo, start, end, lower = 0, upper = 0;
	double u_base_lo = 0, u_base_hi = 0, t_lo = 0, t_hi = 0;
	size_t i_c, j_c, pre_end = 0, pre_start = 0, n_uniform = 0;
	struct level pre = { 0 }, post = { 0 };
	int rc = 0, uniform;

	memset(r, 0, sizeof(*r));
	r->isp_s = NAN;
	r->stand_frequency_hz = NAN;
	r->noise_rms_n = NAN;
	r->ring_snr_db = NAN;
	r->ring_amplitude_n = NAN;
	if (n < 3)
		return ad_error_set(err, AD_ERR_RANGE,
				    "need at least 3 samples to analyse, got %zu", n);
	for (size_t i = 0; i < n; i++) {
		if (!isfinite(t_s[i]) || !isfinite(f_n[i]))
			return ad_error_set(err, AD_ERR_FORMAT,
					    "sample %zu is not a finite number", i + 1);
		if (i > 0 && !(t_s[i] > t_s[i - 1]))
			return ad_error_set(err, AD_ERR_FORMAT,
					    "sample %zu: time %.9g s does not increase (previous "
					    "%.9g s)", i + 1, t_s[i], t_s[i - 1]);
	}
	if (o->mass_loss && !(o->prop_mass_kg > 0))
		return ad_error_set(err, AD_ERR_ARG,
				    "the mass-loss correction needs the propellant mass "
				    "(--prop-mass KG)");
	/* the corrected curve is built in the caller's array when given */
	c = corrected_n ? corrected_n : malloc(n * sizeof(double));
	raw_c = o->mass_loss ? malloc(n * sizeof(double)) : NULL;
	dts = malloc((n - 1 < DT_SAMPLE_MAX ? n - 1 : DT_SAMPLE_MAX) * sizeof(double));
	if (!c || (o->mass_loss && !raw_c) || !dts) {
		rc = ad_error_set(err, AD_ERR_NOMEM, "out of memory");
		goto cleanup;
	}
	/*
	 * Sample step: the mean of the steps shorter than 1.5 median steps
	 * (gaps excluded; the median alone misreads a logger whose integer
	 * millisecond stamps alternate 12, 13, 12 ms). Uniform when every step
	 * is within UNIFORM_TOL of it. The median comes from at most
	 * DT_SAMPLE_MAX steps spread over the record.
	 */
	{
		size_t m = n - 1 < DT_SAMPLE_MAX ? n - 1 : DT_SAMPLE_MAX, cnt = 0;
		double med, sum = 0;
		for (size_t k = 0; k < m; k++) {
			size_t i = 1 + (size_t)((double)k * (double)(n - 1) / (double)m);
			dts[k] = t_s[i] - t_s[i - 1];
		}
		med = median_inplace(dts, m);
		for (size_t i = 1; i < n; i++) {
			double d = t_s[i] - t_s[i - 1];
			if (d < 1.5 * med) {
				sum += d;
				cnt++;
			}
		}
		dt = sum / (double)cnt;
	}
	for (size_t i = 1; i < n; i++)
		n_uniform += fabs(t_s[i] - t_s[i - 1] - dt) <= UNIFORM_TOL * dt;
	uniform = n_uniform == n - 1;
	r->samples = n;
	r->rate_hz = 1.0 / dt;
	r->uniform = uniform;

	/* 1. coarse burn on the raw record: 5 % of the rise above the start
	 * level, the start level being the median of the first half of what
	 * precedes the first half-peak sample (a record that starts at
	 * ignition has a start level of its first sample). */
	{
		size_t i_half;
		fmax_raw = f_n[0];
		for (size_t i = 1; i < n; i++)
			if (f_n[i] > fmax_raw)
				fmax_raw = f_n[i];
		if (!(fmax_raw > f_n[0]) && !(fmax_raw > 0)) {
			rc = ad_error_set(err, AD_ERR_NUMERIC,
					  "no thrust in the record: the force never rises above "
					  "its starting level");
			goto cleanup;
		}
		for (i_half = 0; i_half < n && !(f_n[i_half] > 0.5 * (f_n[0] + fmax_raw));
		     i_half++)
			;
		if (i_half / 2 >= 1) {
			memcpy(c, f_n, (i_half / 2) * sizeof(double));
			base_lo = median_inplace(c, i_half / 2);
		} else {
			base_lo = f_n[0];
		}
	}
	{
		/* a cell wired or calibrated the wrong way round reads the burn
		 * as a dip: say so rather than analyse the noise */
		double fmin_raw = f_n[0];
		for (size_t i = 1; i < n; i++)
			if (f_n[i] < fmin_raw)
				fmin_raw = f_n[i];
		if (base_lo - fmin_raw > 2.0 * (fmax_raw - base_lo)) {
			rc = ad_error_set(err, AD_ERR_NUMERIC,
					  "the force falls to %.6g N from its starting level of "
					  "%.6g N and rises only to %.6g N: thrust must be "
					  "positive (is the load cell or its calibration slope "
					  "reversed?)", fmin_raw, base_lo, fmax_raw);
			goto cleanup;
		}
	}
	thr_c = base_lo + THRUST_BURN_FRACTION * (fmax_raw - base_lo);
	for (i_c = 0; i_c < n && !(f_n[i_c] > thr_c && run_above(f_n, n, i_c, SPIKE_RUN, thr_c));
	     i_c++)
		;
	if (i_c == n)
		i_c = 0;
	for (j_c = n - 1; j_c > i_c && !(f_n[j_c] > thr_c); j_c--)
		;

	/* 2. tare window: before the coarse ignition, less a guard */
	guard = fmax(WINDOW_GUARD_S, WINDOW_GUARD_SAMPLES * dt);
	pre_end = lower_index(t_s, n, t_s[i_c] - guard);
	if (pre_end < LEVEL_MIN_SAMPLES && i_c >= LEVEL_MIN_SAMPLES + 2)
		pre_end = i_c - 2;	/* a short pre-trigger: a smaller guard */
	if (o->tare_window_s > 0 && pre_end > 0)
		pre_start = lower_index(t_s, n, t_s[pre_end - 1] - o->tare_window_s);
	if (pre_end >= pre_start + LEVEL_MIN_SAMPLES) {
		if (robust_level(t_s, f_n, pre_start, pre_end, &pre) != 0) {
			rc = ad_error_set(err, AD_ERR_NOMEM, "out of memory");
			goto cleanup;
		}
		r->tare_n = pre.mean;
		r->noise_rms_n = pre.sigma;
		r->tare_uncertainty_n = pre.u_mean;
		r->tare_samples = pre.kept;
		r->tare_outliers = pre.n - pre.kept;
		r->tare_start_s = t_s[pre_start];
		r->tare_end_s = t_s[pre_end - 1];
		tare_t = pre.t_mid;
	} else {
		/* a curve that starts at ignition (.eng data, trimmed CSV) */
		r->tare_n = 0;
		r->tare_samples = 0;
		pre_end = 0;
		ad_info(err, "fewer than %d samples before ignition: no tare subtracted",
			LEVEL_MIN_SAMPLES);
	}
	u_base_lo = u_base_hi = r->tare_uncertainty_n;

	/* 3. drift: a line through the pre and post levels */
	if (o->drift_correction) {
		size_t post_start = lower_index(t_s, n, t_s[j_c] + guard), post_end = n;
		if (o->post_window_s > 0 && n > 0)
			post_start = lower_index(t_s, n, t_s[n - 1] - o->post_window_s) > post_start
				     ? lower_index(t_s, n, t_s[n - 1] - o->post_window_s)
				     : post_start;
		else if (post_start < n)
			/* auto: the last half of what follows burnout (the tail-off
			 * and the ring-down are in the first half) */
			post_start += (n - post_start) / 2;
		if (r->tare_samples == 0) {
			rc = ad_error_set(err, AD_ERR_RANGE,
					  "drift correction needs a pre-ignition window: the "
					  "record has fewer than %d samples before ignition",
					  LEVEL_MIN_SAMPLES);
			goto cleanup;
		}
		if (post_start + LEVEL_MIN_SAMPLES > post_end) {
			rc = ad_error_set(err, AD_ERR_RANGE,
					  "drift correction needs a post-burn window: the record "
					  "ends %.3g s after burnout, too short for %d samples "
					  "after the tail", t_s[n - 1] - t_s[j_c],
					  LEVEL_MIN_SAMPLES);
			goto cleanup;
		}
		if (robust_level(t_s, f_n, post_start, post_end, &post) != 0) {
			rc = ad_error_set(err, AD_ERR_NOMEM, "out of memory");
			goto cleanup;
		}
		/* on a vertical stand the post level also holds the burnt
		 * propellant's weight: that is not drift */
		if (o->mass_loss)
			post.mean += o->prop_mass_kg * AD_G0;
		slope = (post.mean - pre.mean) / (post.t_mid - pre.t_mid);
		r->drift_n_per_s = slope;
		r->post_start_s = t_s[post_start];
		r->post_end_s = t_s[post_end - 1];
		u_base_hi = post.u_mean;
		t_lo = pre.t_mid;
		t_hi = post.t_mid;
	}
	for (size_t i = 0; i < n; i++)
		c[i] = f_n[i] - (r->tare_n + slope * (t_s[i] - tare_t));

	/* 4. mass loss: the cell sees the motor's weight fall by
	 * m_prop g0 phi(t), phi = impulse delivered so far / total impulse
	 * (propellant consumption proportional to impulse, i.e. a constant
	 * effective exhaust velocity). phi depends on the true thrust, so the
	 * correction is iterated to its fixed point. */
	if (o->mass_loss) {
		memcpy(raw_c, c, n * sizeof(double));
		double w = o->prop_mass_kg * AD_G0;
		tmp = malloc(n * sizeof(double));
		if (!tmp) {
			rc = ad_error_set(err, AD_ERR_NOMEM, "out of memory");
			goto cleanup;
		}
		for (int it = 0; it < MASS_LOSS_ITERATIONS; it++) {
			double i0, b0, tot, cum = 0;
			if (burn_window(t_s, c, n, THRUST_BURN_FRACTION, SPIKE_RUN, &i0, &b0,
					NULL, NULL, NULL) != 0)
				break;
			thrust_region(t_s, c, n, i0, b0, &start, &end);
			tot = thrust_integrate(t_s, c, n, start, end);
			if (!(tot > 0))
				break;
			for (size_t i = 0; i < n; i++) {
				if (i > 0)
					cum += segment_area(t_s, c, i, start, end);
				tmp[i] = t_s[i] <= start ? 0 : t_s[i] >= end ? 1 : cum / tot;
			}
			for (size_t i = 0; i < n; i++)
				c[i] = raw_c[i] + w * tmp[i];
		}
		r->mass_loss_n = w;
	}

	/* 5. ringing on the corrected, unfiltered record */
	if (uniform) {
		double i0, pk;
		if (burn_window(t_s, c, n, THRUST_BURN_FRACTION, SPIKE_RUN, &i0, NULL, NULL,
				&pk, NULL) == 0) {
			size_t ii = lower_index(t_s, n, i0);
			r->stand_frequency_hz = find_ringing(c, n, r->rate_hz, pk, ii, pre_end,
							     &r->ring_snr_db,
							     &r->ring_amplitude_n, err);
		}
	}

	/* 6. the filter, only when asked for */
	if (o->filter_kind != THRUST_FILTER_NONE) {
		if (!uniform) {
			rc = ad_error_set(err, AD_ERR_ARG,
					  "--filter needs uniformly sampled data (steps vary "
					  "by more than %.0f %% of %.6g s)", 100 * UNIFORM_TOL, dt);
			goto cleanup;
		}
		if (o->filter_kind == THRUST_FILTER_LOWPASS)
			rc = spectrum_lowpass(c, n, r->rate_hz, o->filter_hz, 0, err);
		else
			rc = spectrum_notch(c, n, r->rate_hz, o->filter_hz,
					    o->notch_width_hz > 0 ? o->notch_width_hz
								  : THRUST_NOTCH_WIDTH_HZ, err);
		if (rc)
			goto cleanup;
		r->filtered = 1;
	}

	/* 7. the certification numbers */
	if (burn_window(t_s, c, n, THRUST_BURN_FRACTION, SPIKE_RUN, &ign, &bo,
			&r->window_impulse_ns, &r->peak_thrust_n, &r->peak_time_s) != 0) {
		rc = ad_error_set(err, AD_ERR_NUMERIC,
				  "no thrust after the tare: the corrected force never "
				  "rises above zero");
		goto cleanup;
	}
	r->ignition_time_s = ign;
	r->burnout_time_s = bo;
	r->burn_time_s = bo - ign;
	if (!(r->burn_time_s > 0)) {
		rc = ad_error_set(err, AD_ERR_NUMERIC,
				  "the thrust is above 5 %% of its peak for no measurable time "
				  "(a single spike?)");
		goto cleanup;
	}
	thrust_region(t_s, c, n, ign, bo, &start, &end);
	r->thrust_start_s = start;
	r->thrust_end_s = end;
	r->total_impulse_ns = thrust_integrate(t_s, c, n, start, end);
	r->average_thrust_n = r->window_impulse_ns / r->burn_time_s;
	if (thrust_impulse_class(r->total_impulse_ns, r->impulse_class,
				 sizeof(r->impulse_class), &lower, &upper) != 0) {
		rc = ad_error_set(err, AD_ERR_NUMERIC,
				  "total impulse %.6g N s has no impulse class",
				  r->total_impulse_ns);
		goto cleanup;
	}
	r->class_lower_ns = lower;
	r->class_upper_ns = upper;
	r->percent_of_class = 100.0 * (r->total_impulse_ns - lower) / (upper - lower);
	thrust_designation(r->impulse_class, r->average_thrust_n, o->delay_s,
			   r->designation, sizeof(r->designation));
	if (o->prop_mass_kg > 0)
		r->isp_s = r->total_impulse_ns / (o->prop_mass_kg * AD_G0);

	/*
	 * Uncertainty of the total impulse (k = 1), three independent parts
	 * (GUM, JCGM 100:2008, eq. 10 with unit sensitivities):
	 *  - calibration: the slope's relative uncertainty scales the impulse;
	 *  - noise: N independent samples of rms sigma in a trapezoid sum of
	 *    step dt give sigma dt sqrt(N);
	 *  - baseline: the integral of a baseline error e(t) over the region
	 *    is T e(t_mid); e(t_mid) interpolates the pre (and post) level
	 *    errors linearly.
	 */
	{
		size_t a = lower_index(t_s, n, start), b = lower_index(t_s, n, end);
		double T = end - start, lam = 0, u_base;
		r->window_samples = b > a ? b - a : 0;
		r->u_cal_ns = o->cal_rel_uncertainty * r->total_impulse_ns;
		r->u_noise_ns = isfinite(r->noise_rms_n)
				? r->noise_rms_n * dt * sqrt((double)r->window_samples) : 0;
		if (o->drift_correction && t_hi > t_lo) {
			lam = (0.5 * (start + end) - t_lo) / (t_hi - t_lo);
			u_base = hypot((1 - lam) * u_base_lo, lam * u_base_hi);
		} else {
			u_base = u_base_lo;
		}
		r->u_tare_ns = T * u_base;
		r->impulse_uncertainty_ns = sqrt(r->u_cal_ns * r->u_cal_ns +
						 r->u_noise_ns * r->u_noise_ns +
						 r->u_tare_ns * r->u_tare_ns);
	}
cleanup:
	if (c != corrected_n)
		free(c);
	free(raw_c);
	free(dts);
	free(tmp);
	return rc;
}
