/*
 * stand.h - the static-test stand as a second-order instrument, and its
 * dynamics taken out of a thrust record (docs/analysis.md, "Stand
 * compensation"). The indicated force x(t) follows the thrust F(t) as
 *
 *     x'' + 2 zeta w x' + w^2 x = w^2 F,      w = 2 pi f_n
 *
 * (Doebelin, Measurement Systems: Application and Design, ch. 3, the
 * second-order instrument; Ogata, Modern Control Engineering, sec. 5-3),
 * which inverts exactly as F = x + (2 zeta / w) x' + x'' / w^2. The
 * inverse's gain grows as (f / f_n)^2 above f_n, so it is applied to a
 * zero-phase low-passed x whose cut-off is stated.
 *
 * Pure functions on uniformly sampled arrays (newtons at rate_hz);
 * nothing here reads files or prints.
 */
#ifndef AN_STAND_H
#define AN_STAND_H

#include <stddef.h>

#include "common/err.h"

/* The low-pass cut-off when none is given: 2.5 f_n, inside the usual
 * 1.5-3 f_n compromise. The compensated curve is the motor's curve
 * low-passed (the inversion is exact), plus the record's noise times
 * stand_noise_gain: a higher cut-off keeps the corners of the curve
 * sharper, a lower one the noise smaller. Measured (docs/analysis.md):
 * the G80T through a 90 Hz, zeta 0.02 stand, 0.1 N rms noise, largest
 * error of the compensated curve 2.6 / 2.0 / 1.5 / 1.2 % of the peak at
 * 1.5 / 2 / 2.5 / 3 f_n, white-noise gain 0.23 / 0.45 / 0.81 / 1.30;
 * with 1 N rms noise the peak's error is 0.2 / 0.8 / 2.0 / 3.6 %. */
#define STAND_LOWPASS_REL 2.5
/* The low-pass stays below this fraction of the sample rate. */
#define STAND_LOWPASS_MAX_RATE_REL 0.4
/* The stand must be resolved: f_n at most this fraction of the rate. */
#define STAND_FN_MAX_RATE_REL 0.25

struct stand_model {
	double natural_frequency_hz;	/* f_n */
	double damping_ratio;		/* zeta */
};

/* The default cut-off for a stand of fn_hz sampled at rate_hz:
 * STAND_LOWPASS_REL x f_n, at most STAND_LOWPASS_MAX_RATE_REL x rate. */
double stand_lowpass_default_hz(double fn_hz, double rate_hz);

/*
 * Zero-phase low-pass of x[0..n) in place: a second-order Butterworth
 * (bilinear transform with the cut-off prewarped) run forward and
 * backward, so that no time shift enters; amplitude response
 * 1 / (1 + (f / cutoff)^4), -6 dB at the cut-off. The record is extended
 * at both ends by its point reflection (value and slope continue, as
 * scipy's filtfilt does) over three periods of the cut-off and the filter
 * starts in its steady state. AD_ERR_ARG for a cut-off outside
 * 0 .. 0.45 x rate or fewer than 4 samples.
 */
int stand_lowpass(double *x, size_t n, double rate_hz, double cutoff_hz,
		  struct ad_error *err);

/*
 * The stand's dynamics taken out of x[0..n) (indicated force, N):
 * out = y + (2 zeta / w) y' + y'' / w^2 with y the stand_lowpass of x at
 * lowpass_hz (0: stand_lowpass_default_hz), the derivatives central
 * differences scaled so that the difference equation is exact at f_n
 * (the central first difference has gain sin(theta)/T, the second
 * (2 sin(theta/2)/T)^2, at theta = w T). out may be x. *lowpass_used_hz
 * (may be NULL) gets the cut-off. AD_ERR_ARG for a model out of range
 * (f_n <= 0 or above STAND_FN_MAX_RATE_REL x rate, zeta outside 0 .. 2).
 */
int stand_compensate(const double *x, size_t n, double rate_hz,
		     const struct stand_model *m, double lowpass_hz, double *out,
		     double *lowpass_used_hz, struct ad_error *err);

/*
 * Noise gain of stand_compensate: the standard deviation of the output
 * for white input noise of unit standard deviation,
 *   sqrt((1/pi) int_0^pi |H(theta)|^4 |G(theta)|^2 dtheta),
 * H the Butterworth's response, G the difference equation's (Parseval).
 */
double stand_noise_gain(const struct stand_model *m, double lowpass_hz, double rate_hz);

/* What a free decay says about the stand. */
struct stand_fit {
	struct stand_model model;		/* f_n and zeta */
	double natural_frequency_stderr_hz;
	double damping_ratio_stderr;
	double damped_frequency_hz;		/* f_d = f_n sqrt(1 - zeta^2) */
	double damping_per_s;			/* D = zeta w */
	double amplitude_n;			/* of the decay at its start */
	double snr_db;				/* 10 log10(A^2 / (2 sigma^2)) of the fit */
	double cycles;				/* full cycles above the noise */
	size_t start, end;			/* the decay analysed: samples [start, end) */
};

/*
 * Tap test: a knock on the stand (unloaded, or with the motor mounted),
 * recorded as x[0..n) at rate_hz: the largest departure from the
 * record's median is the knock; what follows is a free decay
 * A e^{-Dt} sin(w_d t + phi) + c, fitted by the balance analysis's
 * nonlinear least squares (oscill_analyse, which reaches the Cramer-Rao
 * bound), until the decay sinks into the noise. f_n = sqrt(w_d^2 + D^2) /
 * 2 pi, zeta = D / sqrt(w_d^2 + D^2) with their standard errors
 * (oscill_coefficients). AD_ERR_NUMERIC with the reason when the record
 * holds no decay.
 */
int stand_tap_test(const double *x, size_t n, double rate_hz, struct stand_fit *fit,
		   struct ad_error *err);

/*
 * The stand from the fire itself: the ringing that the ignition's rise
 * excites, at the damped frequency damped_hz the ringing detector found,
 * is a free decay between the corners of the curve. The ringing alone is
 * c minus its zero-phase low-pass at damped_hz / 2; its envelope, the rms
 * of each period from i_start to i_end (at most STAND_RING_MAX_S), gives
 * the longest stretch where it decays from a maximum without being
 * excited again, above three times the noise floor (the same rms over
 * [0, i_quiet), the quiet record before ignition; 0: no floor). That
 * stretch is fitted by oscill_analyse: its decay rate is the envelope's,
 * and zeta and f_n follow as in stand_tap_test. AD_ERR_NUMERIC when no
 * stretch of 4 cycles exists or the fit lands off the ringing.
 */
#define STAND_RING_MAX_S 1.0
int stand_ring_damping(const double *c, size_t n, double rate_hz, double damped_hz,
		       size_t i_start, size_t i_end, size_t i_quiet, struct stand_fit *fit,
		       struct ad_error *err);

#endif
