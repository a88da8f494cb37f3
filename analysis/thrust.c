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
 *   5. stand ringing frequency (FFTW) on the corrected, unfiltered record,
 *      and the stand compensation (analysis/stand.h) when asked for;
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
/* A burn stands this many noise deviations (of the tare window) above
 * the zero: the largest of 10^6 Gaussian samples is about 5 sigma. */
#define THRUST_MIN_BURN_SNR 10.0
/* The ringing's decay is searched from RING_SETTLE_PERIODS periods after
 * ignition (stand_ring_damping). */
#define RING_SETTLE_PERIODS 2.0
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

/* True when f[i .. i+run-1] are all above thr (run clipped at n). */
static int run_above(const double *f, size_t n, size_t i, size_t run, double thr)
{
	for (size_t k = i; k < i + run && k < n; k++)
		if (!(f[k] > thr))
			return 0;
	return 1;
}

/* The state of one analysis, passed from step to step. */
struct an {
	const double *t, *f;
	size_t n;
	const struct thrust_options *o;
	struct thrust_result *r;
	double *c;			/* the corrected force */
	double dt;
	int uniform;
	size_t run;			/* the crossing rule (curve_guard_run) */
	size_t i_c, j_c;		/* coarse ignition, burnout */
	size_t pre_start, pre_end;	/* tare window */
	struct level pre, post;
	double tare_t, slope, guard;
	double u_base_lo, u_base_hi, t_lo, t_hi;
	struct curve_stats st;
};

static int check_input(const double *t_s, const double *f_n, size_t n,
		       const struct thrust_options *o, struct ad_error *err)
{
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
	return 0;
}

/*
 * Sample step: the mean of the steps shorter than 1.5 median steps (gaps
 * excluded; the median alone misreads a logger whose integer millisecond
 * stamps alternate 12, 13, 12 ms). Uniform when every step is within
 * UNIFORM_TOL of it. The median comes from at most DT_SAMPLE_MAX steps
 * spread over the record.
 */
static int sample_step(struct an *a, struct ad_error *err)
{
	size_t n = a->n, m = n - 1 < DT_SAMPLE_MAX ? n - 1 : DT_SAMPLE_MAX, cnt = 0, nu = 0;
	double *dts = malloc(m * sizeof(double)), med, sum = 0;

	if (!dts)
		return ad_error_set(err, AD_ERR_NOMEM, "out of memory");
	for (size_t k = 0; k < m; k++) {
		size_t i = 1 + (size_t)((double)k * (double)(n - 1) / (double)m);
		dts[k] = a->t[i] - a->t[i - 1];
	}
	med = median_inplace(dts, m);
	free(dts);
	for (size_t i = 1; i < n; i++) {
		double d = a->t[i] - a->t[i - 1];
		if (d < 1.5 * med) {
			sum += d;
			cnt++;
		}
	}
	a->dt = sum / (double)cnt;
	for (size_t i = 1; i < n; i++)
		nu += fabs(a->t[i] - a->t[i - 1] - a->dt) <= UNIFORM_TOL * a->dt;
	a->uniform = nu == n - 1;
	a->r->samples = n;
	a->r->rate_hz = 1.0 / a->dt;
	a->r->uniform = a->uniform;
	/* the noise guard only where the rise has samples enough for it */
	a->run = curve_guard_run(a->r->rate_hz, a->o->motor_file);
	a->r->crossing_run = a->run;
	return 0;
}

/*
 * Step 1, coarse burn on the raw record: 5 % of the rise above the start
 * level, the start level being the median of the first half of what
 * precedes the first half-peak sample (a record that starts at ignition
 * has a start level of its first sample). Refuses a reversed cell.
 */
static int coarse_burn(struct an *a, struct ad_error *err)
{
	const double *f = a->f;
	size_t n = a->n, i_half;
	double fmax = f[0], fmin = f[0], base, thr;

	for (size_t i = 1; i < n; i++) {
		fmax = f[i] > fmax ? f[i] : fmax;
		fmin = f[i] < fmin ? f[i] : fmin;
	}
	if (!(fmax > f[0]) && !(fmax > 0))
		return ad_error_set(err, AD_ERR_NUMERIC,
				    "no burn found: the force never rises above its starting "
				    "level (%.6g N; its largest value is %.6g N)", f[0], fmax);
	for (i_half = 0; i_half < n && !(f[i_half] > 0.5 * (f[0] + fmax)); i_half++)
		;
	if (i_half / 2 >= 1) {
		memcpy(a->c, f, (i_half / 2) * sizeof(double));
		base = median_inplace(a->c, i_half / 2);
	} else {
		base = f[0];
	}
	/* a cell wired or calibrated the wrong way round reads the burn as a
	 * dip: say so rather than analyse the noise */
	if (base - fmin > 2.0 * (fmax - base))
		return ad_error_set(err, AD_ERR_NUMERIC,
				    "the force falls to %.6g N from its starting level of %.6g N "
				    "and rises only to %.6g N: thrust must be positive (is the "
				    "load cell or its calibration slope reversed?)", fmin, base,
				    fmax);
	if (a->run > 1) {
		/* a dense record's noise from its sample-to-sample differences:
		 * white noise of sigma differs by sigma sqrt 2 from sample to
		 * sample, and the median of the differences ignores the burn's
		 * few steep ones */
		double sd;
		for (size_t i = 0; i + 1 < n; i++)
			a->c[i] = fabs(f[i + 1] - f[i]);
		sd = MAD_TO_SIGMA * median_inplace(a->c, n - 1) / sqrt(2.0);
		if (!(fmax - base > THRUST_MIN_BURN_SNR * sd))
			return ad_error_set(err, AD_ERR_NUMERIC,
					    "no burn found: the force peaks at %.4g N, %.3g N above "
					    "its starting level of %.4g N, below the %.3g N threshold "
					    "(%g x its %.3g N rms noise)", fmax, fmax - base, base,
					    THRUST_MIN_BURN_SNR * sd, THRUST_MIN_BURN_SNR, sd);
	}
	thr = base + THRUST_BURN_FRACTION * (fmax - base);
	for (a->i_c = 0; a->i_c < n && !(f[a->i_c] > thr && run_above(f, n, a->i_c, a->run, thr));
	     a->i_c++)
		;
	if (a->i_c == n)
		a->i_c = 0;
	for (a->j_c = n - 1; a->j_c > a->i_c && !(f[a->j_c] > thr); a->j_c--)
		;
	return 0;
}

/* Step 2, the tare window: before the coarse ignition, less a guard. */
static int tare(struct an *a, struct ad_error *err)
{
	struct thrust_result *r = a->r;
	const double *t = a->t;
	size_t n = a->n;

	a->guard = fmax(WINDOW_GUARD_S, WINDOW_GUARD_SAMPLES * a->dt);
	a->pre_end = lower_index(t, n, t[a->i_c] - a->guard);
	if (a->pre_end < LEVEL_MIN_SAMPLES && a->i_c >= LEVEL_MIN_SAMPLES + 2)
		a->pre_end = a->i_c - 2;	/* a short pre-trigger: a smaller guard */
	if (a->o->tare_window_s > 0 && a->pre_end > 0)
		a->pre_start = lower_index(t, n, t[a->pre_end - 1] - a->o->tare_window_s);
	if (a->pre_end >= a->pre_start + LEVEL_MIN_SAMPLES) {
		if (robust_level(t, a->f, a->pre_start, a->pre_end, &a->pre) != 0)
			return ad_error_set(err, AD_ERR_NOMEM, "out of memory");
		r->tare_n = a->pre.mean;
		r->noise_rms_n = a->pre.sigma;
		r->tare_uncertainty_n = a->pre.u_mean;
		r->tare_samples = a->pre.kept;
		r->tare_outliers = a->pre.n - a->pre.kept;
		r->tare_start_s = t[a->pre_start];
		r->tare_end_s = t[a->pre_end - 1];
		a->tare_t = a->pre.t_mid;
	} else {
		/* a curve that starts at ignition (.eng data, trimmed CSV) */
		r->tare_n = 0;
		r->tare_samples = 0;
		a->pre_end = 0;
		ad_info(err, "fewer than %d samples before ignition: no tare subtracted",
			LEVEL_MIN_SAMPLES);
	}
	a->u_base_lo = a->u_base_hi = r->tare_uncertainty_n;
	return 0;
}

/* Step 3, drift: a line through the pre and post levels. */
static int drift(struct an *a, struct ad_error *err)
{
	const struct thrust_options *o = a->o;
	const double *t = a->t;
	size_t n = a->n, post_start = lower_index(t, n, t[a->j_c] + a->guard), post_end = n;

	if (o->post_window_s > 0) {
		size_t p = lower_index(t, n, t[n - 1] - o->post_window_s);
		post_start = p > post_start ? p : post_start;
	} else if (post_start < n) {
		/* auto: the last half of what follows burnout (the tail-off and
		 * the ring-down are in the first half) */
		post_start += (n - post_start) / 2;
	}
	if (a->r->tare_samples == 0)
		return ad_error_set(err, AD_ERR_RANGE,
				    "drift correction needs a pre-ignition window: the record "
				    "has fewer than %d samples before ignition", LEVEL_MIN_SAMPLES);
	if (post_start + LEVEL_MIN_SAMPLES > post_end)
		return ad_error_set(err, AD_ERR_RANGE,
				    "drift correction needs a post-burn window: the record ends "
				    "%.3g s after burnout, too short for %d samples after the tail",
				    t[n - 1] - t[a->j_c], LEVEL_MIN_SAMPLES);
	if (robust_level(t, a->f, post_start, post_end, &a->post) != 0)
		return ad_error_set(err, AD_ERR_NOMEM, "out of memory");
	/* on a vertical stand the post level also holds the burnt
	 * propellant's weight: that is not drift */
	if (o->mass_loss)
		a->post.mean += o->prop_mass_kg * AD_G0;
	a->slope = (a->post.mean - a->pre.mean) / (a->post.t_mid - a->pre.t_mid);
	a->r->drift_n_per_s = a->slope;
	a->r->post_start_s = t[post_start];
	a->r->post_end_s = t[post_end - 1];
	a->u_base_hi = a->post.u_mean;
	a->t_lo = a->pre.t_mid;
	a->t_hi = a->post.t_mid;
	return 0;
}

/*
 * Step 4, mass loss: the cell sees the motor's weight fall by
 * m_prop g0 phi(t), phi = impulse delivered so far / total impulse
 * (propellant consumption proportional to impulse, i.e. a constant
 * effective exhaust velocity). phi depends on the true thrust, so the
 * correction is iterated to its fixed point.
 */
static int mass_loss(struct an *a, struct ad_error *err)
{
	double w = a->o->prop_mass_kg * AD_G0, *raw = malloc(a->n * sizeof(double));
	double *phi = malloc(a->n * sizeof(double));

	if (!raw || !phi) {
		free(raw);
		free(phi);
		return ad_error_set(err, AD_ERR_NOMEM, "out of memory");
	}
	memcpy(raw, a->c, a->n * sizeof(double));
	for (int it = 0; it < MASS_LOSS_ITERATIONS; it++) {
		struct curve_window cw;
		double start, end;
		if (curve_burn_window(a->t, a->c, a->n, THRUST_BURN_FRACTION, a->run, &cw, NULL))
			break;
		curve_thrust_region(a->t, a->c, a->n, cw.ignition_s, cw.burnout_s, &start, &end);
		if (curve_impulse_fraction(a->t, a->c, a->n, start, end, phi) != 0)
			break;
		for (size_t i = 0; i < a->n; i++)
			a->c[i] = raw[i] + w * phi[i];
	}
	a->r->mass_loss_n = w;
	free(raw);
	free(phi);
	return 0;
}

/*
 * Step 5, the stand's ringing on the corrected, unfiltered record: its
 * damped frequency (find_ringing), and, for the compensation, its damping
 * from its decay (stand_ring_damping) between RING_SETTLE_PERIODS
 * periods after ignition (the edge of the rise leaves that long a
 * transient in the ringing's residual) and burnout, the noise floor from
 * the tare window.
 */
static void ringing(struct an *a, struct ad_error *err)
{
	struct thrust_result *r = a->r;
	struct curve_window cw;
	struct stand_fit fit;
	struct ad_error e2 = AD_ERROR_INIT(ad_error_log(err));
	size_t ii, i0, end;

	if (!a->uniform ||
	    curve_burn_window(a->t, a->c, a->n, THRUST_BURN_FRACTION, a->run, &cw, NULL) != 0)
		return;
	ii = lower_index(a->t, a->n, cw.ignition_s);
	r->stand_frequency_hz = find_ringing(a->c, a->n, r->rate_hz, cw.peak_n, ii, a->pre_end,
					     &r->ring_snr_db, &r->ring_amplitude_n, err);
	if (isnan(r->stand_frequency_hz) || a->o->compensation == THRUST_COMP_NONE)
		return;
	i0 = ii + (size_t)(RING_SETTLE_PERIODS * r->rate_hz / r->stand_frequency_hz);
	end = lower_index(a->t, a->n, cw.burnout_s);
	if (stand_ring_damping(a->c, a->n, r->rate_hz, r->stand_frequency_hz, i0, end,
			       a->pre_end, &fit, &e2) != 0) {
		ad_info(err, "ringing: its damping could not be measured: %s", e2.msg);
		return;
	}
	r->ring_damping_ratio = fit.model.damping_ratio;
	r->ring_natural_hz = r->stand_frequency_hz /
			     sqrt(1 - fit.model.damping_ratio * fit.model.damping_ratio);
	ad_info(err, "ringing: damping ratio %.4g (+- %.2g) from its decay over %.4f .. %.4f s "
		"(%.1f dB)", fit.model.damping_ratio, fit.damping_ratio_stderr, a->t[fit.start],
		a->t[fit.end - 1], fit.snr_db);
}

/*
 * Step 5b, the stand's dynamics taken out (stand_compensate): with the
 * rig's f_n and zeta when given, else with the ringing detected. When
 * neither is there, or the sampling cannot resolve the stand, the curve
 * keeps the stand's response and a warning says why.
 */
static int compensate(struct an *a, double *uncompensated, struct ad_error *err)
{
	const struct thrust_options *o = a->o;
	struct thrust_result *r = a->r;
	struct ad_error e2 = AD_ERROR_INIT(ad_error_log(err));
	struct stand_model m;
	double fc;
	int rc;

	for (size_t i = 0; i < a->n; i++)
		r->peak_raw_n = i == 0 || a->c[i] > r->peak_raw_n ? a->c[i] : r->peak_raw_n;
	if (uncompensated)
		memcpy(uncompensated, a->c, a->n * sizeof(double));
	ad_strlcpy(r->comp_source, "none", sizeof(r->comp_source));
	if (o->compensation == THRUST_COMP_NONE)
		return 0;
	if (o->stand_fn_hz > 0) {
		m.natural_frequency_hz = o->stand_fn_hz;
		m.damping_ratio = o->stand_zeta;
	} else if (isfinite(r->ring_natural_hz)) {
		m.natural_frequency_hz = r->ring_natural_hz;
		m.damping_ratio = r->ring_damping_ratio;
	} else {
		ad_warn(err, "stand compensation: %s: the curve keeps the stand's response",
			isfinite(r->stand_frequency_hz)
				? "the ringing's damping could not be measured"
				: "no stand frequency in the rig and no ringing in the record");
		return 0;
	}
	if (!a->uniform) {
		ad_warn(err, "stand compensation needs uniform sampling: the curve keeps the "
			"stand's response");
		return 0;
	}
	rc = stand_compensate(a->c, a->n, r->rate_hz, &m, o->comp_lowpass_hz, a->c, &fc, &e2);
	if (rc && o->comp_lowpass_hz > 0)
		return ad_error_set(err, rc, "%s", e2.msg);
	if (rc) {
		ad_warn(err, "stand compensation not applied: %s", e2.msg);
		return 0;
	}
	if (o->stand_fn_hz > 0 && isfinite(r->stand_frequency_hz)) {
		double fd = m.natural_frequency_hz * sqrt(1 - m.damping_ratio * m.damping_ratio);
		if (fabs(fd - r->stand_frequency_hz) > THRUST_COMP_DISAGREE_REL * fd)
			ad_warn(err, "the rig's stand rings at %.4g Hz (f_n %.4g Hz, zeta %.3g) but "
				"this record rings at %.4g Hz: the rig's values are used (a tap "
				"on the stand with the motor mounted measures what it fires "
				"with)", fd, m.natural_frequency_hz, m.damping_ratio,
				r->stand_frequency_hz);
	}
	r->compensated = 1;
	ad_strlcpy(r->comp_source, o->stand_fn_hz > 0 ? "rig" : "detected",
		   sizeof(r->comp_source));
	r->comp_frequency_hz = m.natural_frequency_hz;
	r->comp_damping_ratio = m.damping_ratio;
	r->comp_lowpass_hz = fc;
	r->comp_noise_gain = stand_noise_gain(&m, fc, r->rate_hz);
	if (r->tare_samples > 0) {
		struct level lv;
		if (robust_level(a->t, a->c, a->pre_start, a->pre_end, &lv) == 0)
			r->comp_noise_rms_n = lv.sigma;
	}
	return 0;
}

/* Step 6, the filter, only when asked for. */
static int filter(struct an *a, struct ad_error *err)
{
	const struct thrust_options *o = a->o;
	int rc;

	if (o->filter_kind == THRUST_FILTER_NONE)
		return 0;
	if (!a->uniform)
		return ad_error_set(err, AD_ERR_ARG,
				    "--filter needs uniformly sampled data (steps vary by more "
				    "than %.0f %% of %.6g s)", 100 * UNIFORM_TOL, a->dt);
	if (o->filter_kind == THRUST_FILTER_LOWPASS)
		rc = spectrum_lowpass(a->c, a->n, a->r->rate_hz, o->filter_hz, 0, err);
	else
		rc = spectrum_notch(a->c, a->n, a->r->rate_hz, o->filter_hz,
				    o->notch_width_hz > 0 ? o->notch_width_hz
							  : THRUST_NOTCH_WIDTH_HZ, err);
	if (rc)
		return rc;
	a->r->filtered = 1;
	return 0;
}

/*
 * Step 7, the certification numbers (analysis/curve.h), after making sure
 * there is a burn: with a tare window the peak must stand
 * THRUST_MIN_BURN_SNR noise deviations above the zero.
 */
static int certify(struct an *a, struct ad_error *err)
{
	const struct thrust_options *o = a->o;
	struct thrust_result *r = a->r;
	struct curve_stats *st = &a->st;
	double peak = a->c[0];
	int rc;

	for (size_t i = 1; i < a->n; i++)
		peak = a->c[i] > peak ? a->c[i] : peak;
	if (r->tare_samples > 0 && !(peak > THRUST_MIN_BURN_SNR * r->noise_rms_n))
		return ad_error_set(err, AD_ERR_NUMERIC,
				    "no burn found: the corrected force peaks at %.4g N, below "
				    "the %.4g N threshold (%g x the %.3g N rms noise of the tare "
				    "window)", peak, THRUST_MIN_BURN_SNR * r->noise_rms_n,
				    THRUST_MIN_BURN_SNR, r->noise_rms_n);
	if ((rc = curve_stats(a->t, a->c, a->n, a->run, st, err)) != 0)
		return rc;
	r->ignition_time_s = st->w.ignition_s;
	r->burnout_time_s = st->w.burnout_s;
	r->burn_time_s = st->burn_time_s;
	r->window_impulse_ns = st->w.window_impulse_ns;
	r->peak_thrust_n = st->peak_thrust_n;
	r->peak_time_s = st->w.peak_time_s;
	r->thrust_start_s = st->thrust_start_s;
	r->thrust_end_s = st->thrust_end_s;
	r->total_impulse_ns = st->total_impulse_ns;
	r->average_thrust_n = st->average_thrust_n;
	memcpy(r->impulse_class, st->impulse_class, sizeof(r->impulse_class));
	r->class_lower_ns = st->class_lower_ns;
	r->class_upper_ns = st->class_upper_ns;
	r->percent_of_class = st->percent_of_class;
	curve_designation(r->impulse_class, r->average_thrust_n, o->delay_s, r->designation,
			  sizeof(r->designation));
	if (o->prop_mass_kg > 0)
		r->isp_s = r->total_impulse_ns / (o->prop_mass_kg * AD_G0);
	r->curve = *st;
	r->complete = !curve_cut_off(a->t, a->c, a->n, st, r->end_reason,
				     sizeof(r->end_reason));
	if (!r->complete)
		ad_warn(err, "%s", r->end_reason);
	return 0;
}

/*
 * Uncertainty of the total impulse (k = 1), three independent parts
 * (GUM, JCGM 100:2008, eq. 10 with unit sensitivities):
 *  - calibration: the slope's relative uncertainty scales the impulse;
 *  - noise: N independent samples of rms sigma in a trapezoid sum of
 *    step dt give sigma dt sqrt(N);
 *  - baseline: the integral of a baseline error e(t) over the region is
 *    T e(t_mid); e(t_mid) interpolates the pre (and post) level errors
 *    linearly.
 */
static void uncertainty(struct an *a)
{
	struct thrust_result *r = a->r;
	double start = r->thrust_start_s, end = r->thrust_end_s;
	size_t i0 = lower_index(a->t, a->n, start), i1 = lower_index(a->t, a->n, end);
	double T = end - start, lam, u_base;

	r->window_samples = i1 > i0 ? i1 - i0 : 0;
	r->u_cal_ns = a->o->cal_rel_uncertainty * r->total_impulse_ns;
	r->u_noise_ns = isfinite(r->noise_rms_n)
			? r->noise_rms_n * a->dt * sqrt((double)r->window_samples) : 0;
	if (a->o->drift_correction && a->t_hi > a->t_lo) {
		lam = (0.5 * (start + end) - a->t_lo) / (a->t_hi - a->t_lo);
		u_base = hypot((1 - lam) * a->u_base_lo, lam * a->u_base_hi);
	} else {
		u_base = a->u_base_lo;
	}
	r->u_tare_ns = T * u_base;
	r->impulse_uncertainty_ns = sqrt(r->u_cal_ns * r->u_cal_ns + r->u_noise_ns * r->u_noise_ns +
					 r->u_tare_ns * r->u_tare_ns);
}

static void result_init(struct thrust_result *r)
{
	memset(r, 0, sizeof(*r));
	r->isp_s = NAN;
	r->stand_frequency_hz = NAN;
	r->noise_rms_n = NAN;
	r->ring_snr_db = NAN;
	r->ring_amplitude_n = NAN;
	r->comp_frequency_hz = NAN;
	r->comp_damping_ratio = NAN;
	r->comp_lowpass_hz = NAN;
	r->comp_noise_gain = NAN;
	r->comp_noise_rms_n = NAN;
	r->ring_damping_ratio = NAN;
	r->ring_natural_hz = NAN;
	r->complete = 1;
	ad_strlcpy(r->comp_source, "none", sizeof(r->comp_source));
}

int thrust_analyse_curves(const double *t_s, const double *f_n, size_t n,
			  const struct thrust_options *o, struct thrust_result *r,
			  double *corrected_n, double *uncompensated_n, struct ad_error *err)
{
	struct an a = { .t = t_s, .f = f_n, .n = n, .o = o, .r = r };
	int rc;

	result_init(r);
	if ((rc = check_input(t_s, f_n, n, o, err)) != 0)
		return rc;
	/* the corrected curve is built in the caller's array when given */
	a.c = corrected_n ? corrected_n : malloc(n * sizeof(double));
	if (!a.c)
		return ad_error_set(err, AD_ERR_NOMEM, "out of memory");
	if ((rc = sample_step(&a, err)) || (rc = coarse_burn(&a, err)) || (rc = tare(&a, err)) ||
	    (o->drift_correction && (rc = drift(&a, err))))
		goto out;
	for (size_t i = 0; i < n; i++)
		a.c[i] = f_n[i] - (r->tare_n + a.slope * (t_s[i] - a.tare_t));
	if (o->mass_loss && (rc = mass_loss(&a, err)))
		goto out;
	ringing(&a, err);
	if ((rc = compensate(&a, uncompensated_n, err)) || (rc = filter(&a, err)) ||
	    (rc = certify(&a, err)))
		goto out;
	uncertainty(&a);
out:
	if (a.c != corrected_n)
		free(a.c);
	return rc;
}

int thrust_analyse(const double *t_s, const double *f_n, size_t n,
		   const struct thrust_options *o, struct thrust_result *r,
		   double *corrected_n, struct ad_error *err)
{
	return thrust_analyse_curves(t_s, f_n, n, o, r, corrected_n, NULL, err);
}

int thrust_export(const double *t_s, const double *corrected_n, size_t n,
		  const struct thrust_result *r, size_t max_points, struct motor_curve *out,
		  struct curve_export_report *rep, struct ad_error *err)
{
	struct curve_export_opts eo = { 0 };

	eo.max_points = max_points;
	eo.impulse_uncertainty_ns = r->impulse_uncertainty_ns;
	eo.noise_rms_n = isfinite(r->comp_noise_rms_n) ? r->comp_noise_rms_n
			 : isfinite(r->noise_rms_n)	? r->noise_rms_n
							: 0;
	return curve_export(t_s, corrected_n, n, &r->curve, &eo, out, rep, err);
}
