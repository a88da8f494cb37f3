/* Unit tests of analysis/spectrum.c: peak frequency and amplitude of
 * synthetic tones against their known parameters, and the zero-phase
 * low-pass / notch on known mixtures. */
#include "tests/test.h"

#include <stdlib.h>

#include "analysis/spectrum.h"
#include "common/util.h"

static double *tone(size_t n, double rate, double f, double a, double phase)
{
	double *x = malloc(sizeof(double) * n);
	for (size_t i = 0; i < n; i++)
		x[i] = a * sin(2 * AD_PI * f * (double)i / rate + phase);
	return x;
}

/* Deterministic Gaussian noise (Box-Muller on a 64-bit LCG). */
static double lcg_u(unsigned long long *s)
{
	*s = *s * 6364136223846793005ULL + 1442695040888963407ULL;
	return ((double)(*s >> 11) + 0.5) / 9007199254740992.0;
}
static double gauss(unsigned long long *s)
{
	double u = lcg_u(s), v = lcg_u(s);
	return sqrt(-2 * log(u)) * cos(2 * AD_PI * v);
}

/* A tone between bins: the refined estimate is within 5 % of a padded bin
 * (the estimator's bias at pad >= 4), for both windows. */
TEST(peak_frequency_between_bins)
{
	const double rate = 1000;
	const size_t n = 1000;	/* 1 Hz bins unpadded */
	const double freqs[] = { 37.3, 81.77, 123.5, 250.01 };
	for (size_t w = 0; w < 2; w++)
		for (size_t i = 0; i < AD_ARRAY_SIZE(freqs); i++) {
			double *x = tone(n, rate, freqs[i], 2.5, 0.3);
			struct spectrum_peak pk;
			struct ad_error err = TEST_ERROR;
			CHECK_INT(spectrum_find_peak(x, n, rate, 10, 400,
						     w ? SPECTRUM_HANN : SPECTRUM_RECT,
						     4, 10, &pk, &err), 0);
			CHECK(pk.bin_hz <= 0.25 + 1e-12);
			CHECK_NEAR(pk.freq_hz, freqs[i], 0.05 * pk.bin_hz);
			free(x);
		}
}

/* Amplitude of a tone read from the peak: exact for rect on a bin centre,
 * within the Hann scalloping loss at pad 4 (< 1 %) otherwise. */
TEST(peak_amplitude)
{
	const double rate = 2000;
	const size_t n = 2000;
	double *x = tone(n, rate, 100.0, 3.0, 1.0);
	struct spectrum_peak pk;
	CHECK_INT(spectrum_find_peak(x, n, rate, 20, 900, SPECTRUM_RECT, 1, 10, &pk, NULL), 0);
	CHECK_NEAR(pk.freq_hz, 100.0, 1e-9);
	CHECK_REL(pk.magnitude, 3.0, 1e-9);
	free(x);
	x = tone(n, rate, 123.4, 3.0, 0.2);
	CHECK_INT(spectrum_find_peak(x, n, rate, 20, 900, SPECTRUM_HANN, 4, 10, &pk, NULL), 0);
	CHECK_REL(pk.magnitude, 3.0, 0.01);
	free(x);
}

/* A tone buried in noise is found; pure noise is rejected as NUMERIC. */
TEST(peak_snr_threshold)
{
	const double rate = 1000;
	const size_t n = 4096;
	unsigned long long s = 42;
	double *x = tone(n, rate, 63.0, 1.0, 0);
	double *y = malloc(sizeof(double) * n);
	struct spectrum_peak pk;
	struct ad_error err = TEST_ERROR;
	for (size_t i = 0; i < n; i++) {
		double g = gauss(&s);
		x[i] += g;
		y[i] = g;
	}
	CHECK_INT(spectrum_find_peak(x, n, rate, 5, 450, SPECTRUM_HANN, 4, 15, &pk, &err), 0);
	CHECK_NEAR(pk.freq_hz, 63.0, pk.bin_hz);
	CHECK_INT(spectrum_find_peak(y, n, rate, 5, 450, SPECTRUM_HANN, 4, 15, &pk, &err),
		  AD_ERR_NUMERIC);
	CHECK(strstr(err.msg, "noise") != NULL);
	free(x);
	free(y);
}

TEST(peak_bad_arguments)
{
	double x[16] = { 0 };
	struct spectrum_peak pk;
	struct ad_error err = TEST_ERROR;
	CHECK_INT(spectrum_find_peak(x, 4, 100, 1, 10, SPECTRUM_RECT, 1, 0, &pk, &err), AD_ERR_ARG);
	CHECK_INT(spectrum_find_peak(x, 16, 100, 10, 5, SPECTRUM_RECT, 1, 0, &pk, &err), AD_ERR_ARG);
	CHECK_INT(spectrum_find_peak(x, 16, 0, 1, 10, SPECTRUM_RECT, 1, 0, &pk, &err), AD_ERR_ARG);
}

/* One-sided amplitude spectrum: a DC offset reads 0 (mean removed), a
 * tone on a bin reads its amplitude, the bins are k fs / N. */
TEST(amplitude_spectrum)
{
	const double rate = 512;
	const size_t n = 512;
	double *x = tone(n, rate, 32.0, 1.5, 0.7), *f, *a;
	size_t nb;
	for (size_t i = 0; i < n; i++)
		x[i] += 10.0;
	CHECK_INT(spectrum_amplitude(x, n, rate, SPECTRUM_RECT, 1, &f, &a, &nb, NULL), 0);
	CHECK_INT(nb, 257);
	CHECK_NEAR(f[32], 32.0, 1e-12);
	CHECK_NEAR(a[32], 1.5, 1e-9);
	CHECK_NEAR(a[0], 0.0, 1e-9);
	CHECK_NEAR(a[31], 0.0, 1e-9);
	free(f);
	free(a);
	free(x);
}

/* Low-pass of (slow ramp + 10 Hz tone + 200 Hz tone): the 200 Hz tone is
 * gone, the 10 Hz tone and the ramp are untouched (zero phase, also at the
 * ends thanks to the mirror extension). */
TEST(lowpass_known_mixture)
{
	const double rate = 2000;
	const size_t n = 4001;
	double *x = malloc(sizeof(double) * n), maxerr = 0, maxerr_mid = 0;
	for (size_t i = 0; i < n; i++) {
		double t = (double)i / rate;
		x[i] = 5.0 + 2.0 * t + sin(2 * AD_PI * 10 * t) + 0.7 * sin(2 * AD_PI * 200 * t);
	}
	CHECK_INT(spectrum_lowpass(x, n, rate, 50.0, 0, NULL), 0);
	for (size_t i = 0; i < n; i++) {
		double t = (double)i / rate;
		double want = 5.0 + 2.0 * t + sin(2 * AD_PI * 10 * t);
		double e = fabs(x[i] - want);
		if (e > maxerr)
			maxerr = e;
		if (i > n / 10 && i < n - n / 10 && e > maxerr_mid)
			maxerr_mid = e;
	}
	CHECK(maxerr_mid < 2e-3);
	CHECK(maxerr < 0.05);	/* the ramp's kink at the mirror ends costs a little */
	free(x);
}

/* Notch at 50 Hz removes hum and leaves a 12 Hz and a 120 Hz tone, away
 * from the ends (within about 1.5 / width of an end the extension cannot
 * continue the hum exactly and part of it remains: documented). */
TEST(notch_known_mixture)
{
	const double rate = 1000;
	const size_t n = 3000;
	double *x = malloc(sizeof(double) * n), maxerr = 0;
	for (size_t i = 0; i < n; i++) {
		double t = (double)i / rate;
		x[i] = sin(2 * AD_PI * 12 * t) + 0.5 * cos(2 * AD_PI * 120 * t) +
		       0.8 * sin(2 * AD_PI * 50 * t + 0.4);
	}
	CHECK_INT(spectrum_notch(x, n, rate, 50.0, 4.0, NULL), 0);
	for (size_t i = 400; i < n - 400; i++) {
		double t = (double)i / rate;
		double want = sin(2 * AD_PI * 12 * t) + 0.5 * cos(2 * AD_PI * 120 * t);
		if (fabs(x[i] - want) > maxerr)
			maxerr = fabs(x[i] - want);
	}
	CHECK(maxerr < 0.01);
	free(x);
}

TEST(filter_bad_arguments)
{
	double x[8] = { 0 };
	struct ad_error err = TEST_ERROR;
	CHECK_INT(spectrum_lowpass(x, 8, 100, 60, 0, &err), AD_ERR_ARG);
	CHECK(strstr(err.msg, "Nyquist") != NULL);
	CHECK_INT(spectrum_notch(x, 8, 100, 0, 1, &err), AD_ERR_ARG);
	CHECK_INT(spectrum_notch(x, 8, 100, 10, 0, &err), AD_ERR_ARG);
}

/* Single-frequency amplitude: a 3.0 tone reads 3.0 at its frequency,
 * about 0 far from it (Hann sidelobes). */
TEST(tone_amplitude)
{
	const double rate = 1000;
	const size_t n = 2000;
	double *x = tone(n, rate, 77.7, 3.0, 0.5);
	CHECK_REL(spectrum_tone_amplitude(x, n, rate, 77.7, SPECTRUM_HANN), 3.0, 2e-3);
	CHECK_REL(spectrum_tone_amplitude(x, n, rate, 77.7, SPECTRUM_RECT), 3.0, 2e-3);
	CHECK(spectrum_tone_amplitude(x, n, rate, 150.0, SPECTRUM_HANN) < 1e-3);
	free(x);
}
