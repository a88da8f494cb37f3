/*
 * spectrum.h - the one place that includes FFTW (STYLE.md §5).
 *
 * Real-to-complex transforms with FFTW_ESTIMATE plans (reproducible), a
 * windowed magnitude spectrum, and a spectral-peak search with
 * interpolation between bins.
 */
#ifndef AN_SPECTRUM_H
#define AN_SPECTRUM_H

#include <stddef.h>

#include "common/err.h"

enum spectrum_window { SPECTRUM_RECT = 0, SPECTRUM_HANN };

struct spectrum_peak {
	double freq_hz;		/* interpolated peak frequency */
	double magnitude;	/* interpolated magnitude (window-corrected amplitude) */
	double bin_hz;		/* resolution of the (padded) transform */
	double snr_db;		/* peak over the median magnitude in [fmin, fmax] */
};

/*
 * Finds the largest spectral peak of x (n samples at rate_hz) between
 * fmin_hz and fmax_hz. The mean is removed; pad >= 1 zero-pads the
 * transform to at least pad * n points (rounded up to a product of
 * 2, 3, 5, 7); the peak is refined by a parabola through the log
 * magnitudes of the three bins around it (Gaussian interpolation). With
 * pad >= 4 the refined frequency is within 0.05 bin_hz of a pure tone's
 * (tested). AD_ERR_NUMERIC when no peak stands above the noise
 * (snr < min_snr_db); *out is filled even then.
 */
int spectrum_find_peak(const double *x, size_t n, double rate_hz,
		       double fmin_hz, double fmax_hz, enum spectrum_window win,
		       unsigned pad, double min_snr_db, struct spectrum_peak *out,
		       struct ad_error *err);

/*
 * Amplitude of the component of x at freq_hz (a single-bin DFT of the
 * mean-removed, windowed record, scaled like spectrum_find_peak's
 * magnitude: a tone of amplitude A at freq_hz reads A). O(n), no FFT.
 */
double spectrum_tone_amplitude(const double *x, size_t n, double rate_hz,
			       double freq_hz, enum spectrum_window win);

/*
 * One-sided amplitude spectrum: *n_bins = (pad*n)/2 + 1 values into
 * freq_hz[] and amp[] (malloc'd, caller frees).
 */
int spectrum_amplitude(const double *x, size_t n, double rate_hz,
		       enum spectrum_window win, unsigned pad, double **freq_hz,
		       double **amp, size_t *n_bins, struct ad_error *err);

/*
 * Zero-phase filtering in the frequency domain (forward FFT, multiply by
 * a real gain, inverse): a low-pass with cutoff_hz (raised-cosine edge of
 * width transition_hz) or a notch at centre_hz of width width_hz. The
 * signal is extended at both ends by its point reflection (odd
 * extension, value and slope continue) before the transform to avoid
 * wrap-around; within about 1.5 / width (notch) or 1.5 / transition
 * (low-pass) seconds of an end the result is less exact. transition_hz
 * <= 0 picks 0.2 * cutoff_hz; widths narrower than 4 bins of the
 * extended record are widened to that. x is filtered in place.
 */
int spectrum_lowpass(double *x, size_t n, double rate_hz, double cutoff_hz,
		     double transition_hz, struct ad_error *err);
int spectrum_notch(double *x, size_t n, double rate_hz, double centre_hz,
		   double width_hz, struct ad_error *err);

#endif
