/*
 * oscill.h - frequency and damping of a free decay, and what follows from
 * them (reference/dynamic-stability.md, seed 001 = Mandell, "Fundamentals
 * of Dynamic Stability", Model Rocketry, Oct 1968).
 *
 * Pure functions on arrays of uniformly sampled angle values (rad) at
 * rate_hz; nothing here reads files or prints. A free decay is modelled
 * as alpha(t) = A e^{-Dt} sin(w t + phi) + c (+ s t), seed 001 eq 1-3,
 * with D = C2 / (2 I_L) and w = w_d = sqrt(C1/I_L - D^2).
 *
 * Three estimators, each reported as such:
 *   - fft:    frequency of the spectral peak (interpolated). Known bias: the
 *             peak of a release (zero initial rate) sits near
 *             w_n (1 - 4 zeta^4), i.e. about zeta^2/2 above w_d.
 *   - logdec: extrema by least-squares parabolas over +-1/8 period,
 *             peak-to-peak amplitudes (a zero offset cancels), D from a
 *             weighted regression of ln(peak-to-peak) against time.
 *   - nls:    Levenberg-Marquardt fit of the model above (GSL), started
 *             from the two others; standard errors from the covariance
 *             scaled by the residual variance. The headline numbers.
 * plus the Feeny-Liang decrement for Coulomb (dry) friction and an
 * early-versus-late consistency check.
 */
#ifndef AN_OSCILL_H
#define AN_OSCILL_H

#include <stddef.h>

#include "common/err.h"

/* Mandell's optimum damping ratio 1/sqrt(2): fastest return within 5 %. */
#define OSCILL_ZETA_OPTIMUM 0.70710678118654752
/* OpenRocket's dynamic-stability warning bands (users.md, #2498, #3128). */
#define OSCILL_ZETA_SEVERE 0.02
#define OSCILL_ZETA_MARGINAL 0.05
/* Early/late disagreement flagged above this many standard errors (reference). */
#define OSCILL_CONSISTENCY_SIGMA 3.0
/* A free decay needs at least this many full cycles above the noise. */
#define OSCILL_MIN_CYCLES 2.0

/* One estimator's answer. valid = 0: the method could not say (why in note). */
struct oscill_method {
	int valid;
	double freq_hz;		/* damped frequency f_d = w_d / 2 pi */
	double freq_stderr_hz;
	int has_damping;	/* the fft method gives frequency only */
	double damping_per_s;	/* D, 1/s */
	double damping_stderr_per_s;
	char note[96];
};

/* An extremum located by a least-squares parabola. */
struct oscill_extremum {
	double t_s;		/* from the start of the segment */
	double value;		/* rad (signal units) */
	int is_max;
};

struct oscill_opts {
	int fit_drift;		/* add a linear drift s*t to the NLS model */
	double min_cycles;	/* 0: OSCILL_MIN_CYCLES */
	/* frequency search band for the spectrum; 0: 0.05 Hz .. rate/4 */
	double fmin_hz, fmax_hz;
	/*
	 * Block-average oversampled records down to about this many samples
	 * per period before fitting (exact for the model: an average of a
	 * damped sinusoid is a damped sinusoid with the same D and w).
	 * 0: 64; negative: never.
	 */
	int samples_per_period;
};

/* Everything learnt from one free decay. */
struct oscill_result {
	size_t n_samples;	/* of the segment analysed */
	double rate_hz;		/* after any block averaging */
	unsigned decimation;	/* block length used (1: none) */
	struct oscill_method fft, logdec, nls;

	/* NLS parameters (headline) and their standard errors */
	double amplitude_rad, amplitude_stderr_rad;
	double damping_per_s, damping_stderr_per_s;		/* D */
	double omega_d_rad_s, omega_d_stderr_rad_s;		/* w_d */
	double cov_damping_omega;	/* covariance of (D, w_d) */
	double phase_rad;
	double offset_rad, offset_stderr_rad;			/* c */
	double drift_rad_per_s, drift_stderr_rad_per_s;	/* 0 unless fit_drift */
	double residual_rms_rad;	/* sqrt(RSS / (n - p)) */
	double residual_lag1;		/* lag-1 autocorrelation: ~0 white, ~1 turbulence */
	double snr_db;			/* 10 log10(A^2 / (2 sigma^2)) */
	size_t nls_iterations;

	/* extrema used by the decrement methods */
	size_t n_extrema;
	struct oscill_extremum *extrema;	/* owned; oscill_result_free */
	double cycles;		/* full cycles above the noise */

	/* Feeny-Liang: P_{k+1} = r P_k - 2 Delta (1 + r) on peak-to-peak P_k */
	int coulomb_valid;
	double coulomb_rad, coulomb_stderr_rad;		/* Delta = M_f / C1 */
	double coulomb_damping_per_s, coulomb_damping_stderr_per_s;

	/* D from the early and the late third of the extrema */
	int consistency_valid;
	double early_damping_per_s, early_stderr_per_s;
	double late_damping_per_s, late_stderr_per_s;
	int inconsistent;	/* |early - late| > OSCILL_CONSISTENCY_SIGMA sigma */
};

/*
 * Analyses one free decay x[0..n) sampled at rate_hz (x[0] is the first
 * sample after the release). Fails with AD_ERR_NUMERIC and a message for
 * records that have no answer: too short, no oscillation above the noise,
 * fewer than min_cycles cycles (overdamped), a fit that does not converge
 * or gives D <= 0 with growing amplitude. res->extrema is malloc'd even on
 * error (free with oscill_result_free).
 */
int oscill_analyse(const double *x, size_t n, double rate_hz,
		   const struct oscill_opts *opts, struct oscill_result *res,
		   struct ad_error *err);
void oscill_result_free(struct oscill_result *res);

/* ---- the individual estimators (also used by the tests) -------------- */

/*
 * Spectral peak of x between fmin_hz and fmax_hz, zero-padded for the
 * coarse search, interpolated, then refined to the maximum of the
 * record's DTFT. freq_stderr_hz is the standard deviation that white
 * noise of standard deviation sigma gives the peak location (first-order
 * perturbation of the periodogram's maximum); pass sigma = 0 to skip.
 */
int oscill_fft_frequency(const double *x, size_t n, double rate_hz,
			 double fmin_hz, double fmax_hz, double sigma,
			 struct oscill_method *out, struct ad_error *err);

/*
 * Extrema of a decay whose damped frequency is about freq_hz: each one
 * refined by a least-squares parabola over +-1/8 period, alternating
 * max/min, kept while the peak-to-peak amplitude stands above
 * noise_floor (signal units; 0: none). *ext is malloc'd (caller frees).
 */
int oscill_find_extrema(const double *x, size_t n, double rate_hz, double freq_hz,
			double noise_floor, struct oscill_extremum **ext, size_t *n_ext,
			struct ad_error *err);

/*
 * Logarithmic decrement from extrema: D from the weighted regression of
 * ln(peak-to-peak amplitude) against time over all pairs, with its
 * standard error; the frequency from the regression of extremum times
 * against index (half a period apart).
 */
int oscill_logdec(const struct oscill_extremum *ext, size_t n_ext,
		  struct oscill_method *out, struct ad_error *err);

/*
 * Feeny-Liang on successive peak-to-peak amplitudes: regression of
 * P_{k+1} on P_k gives r = e^{-D pi / w_d} and Delta = -b / (2 (1 + r)).
 * omega_d_rad_s comes from the caller (the NLS or logdec frequency).
 */
int oscill_coulomb(const struct oscill_extremum *ext, size_t n_ext, double omega_d_rad_s,
		   double *damping_per_s, double *damping_stderr, double *delta_rad,
		   double *delta_stderr, struct ad_error *err);

/* ---- coefficients and responses -------------------------------------- */

struct oscill_coeff_input {
	double omega_d_rad_s, omega_d_stderr;
	double damping_per_s, damping_stderr;
	double cov_damping_omega;
	double inertia_kgm2, inertia_stderr_kgm2;	/* stderr 0: exact */
	/*
	 * Tare (reference, "Tare"): a wind-off record with a spring gives
	 * (w_n^2)_off and D_off, subtracted so that only the aerodynamic part
	 * remains: K_aero = I_L [(w_d^2 + D^2)_on - (w_d^2 + D^2)_off],
	 * D_aero = D_on - D_off. A coast-down's mechanical viscous term
	 * c_mech / (2 I_L) is added to tare_damping_per_s by the caller.
	 */
	int has_tare;
	double tare_omega_n2, tare_omega_n2_stderr;	/* (rad/s)^2 */
	double tare_damping_per_s, tare_damping_stderr;
	double airspeed_mps;	/* 0: unknown (no K1, K2, Cm) */
	double rho_kg_m3;	/* 0: unknown */
	double ref_area_m2;	/* 0: no Cm_alpha, Cm_q */
	double ref_length_m;
};

struct oscill_coeffs {
	double damping_per_s, damping_stderr;	/* D (after any tare) */
	double omega_n_rad_s, omega_n_stderr;
	double natural_freq_hz, natural_freq_stderr_hz;
	double damped_freq_hz, damped_freq_stderr_hz;
	double zeta, zeta_stderr;
	double c1_nm_per_rad, c1_stderr;	/* I_L (w_d^2 + D^2) */
	double c2_nms_per_rad, c2_stderr;	/* 2 I_L D */
	int has_k;				/* airspeed and rho known */
	double k1_m3, k1_stderr;		/* C1 / (1/2 rho V^2) */
	double k2_m4, k2_stderr;		/* C2 / (1/2 rho V) */
	int has_cm;				/* and reference area, length */
	double cm_alpha_per_rad, cm_alpha_stderr;	/* -C1 / (q A d) */
	double cm_q_sum_per_rad, cm_q_sum_stderr;	/* -8 I_L D / (rho V A d^2) */
	double reduced_frequency;		/* k = w_n d / (2 V) (has_cm) */
};

/* Exact inversion (reference: "Using w_d^2 alone under-reads C1"). */
int oscill_coefficients(const struct oscill_coeff_input *in, struct oscill_coeffs *out,
			struct ad_error *err);

/* Mandell's responses of the rocket with (I_L, C1, zeta), seed 001. */
struct oscill_responses {
	int has_resonance;		/* zeta < 1/sqrt 2 */
	double resonance_rad_s;		/* eq 40: w_n sqrt(1 - 2 zeta^2) */
	double resonance_ar_rad_per_nm;	/* eq 41: 1 / (2 C1 zeta sqrt(1 - zeta^2)) */
	double step_final_rad_per_nm;	/* 1 / C1 */
	double step_peak_rad_per_nm;	/* eq 17: (1/C1)(1 + e^{-pi zeta / sqrt(1 - zeta^2)}) */
	double step_peak_time_s;	/* pi / w_d */
	double impulse_rate_rad_s_per_nms;	/* eq 22b: 1 / I_L */
	double impulse_peak_rad_per_nms;	/* eq 25, 28, 31 (see oscill_coeff.c) */
	double impulse_peak_time_s;
};

int oscill_responses(double inertia_kgm2, double c1_nm_per_rad, double zeta,
		     struct oscill_responses *out, struct ad_error *err);

enum oscill_band {
	OSCILL_UNSTABLE = 0,	/* C1 <= 0 (OpenRocket: Ccm >= 0) */
	OSCILL_DIVERGENT,	/* zeta <= 0 */
	OSCILL_SEVERE,		/* 0 < zeta < 0.02 */
	OSCILL_MARGINAL,	/* 0.02 <= zeta < 0.05 */
	OSCILL_UNDERDAMPED,	/* 0.05 <= zeta < 0.7071: oscillates, acceptable */
	OSCILL_OVERDAMPED,	/* zeta >= 0.7071: slower than optimum return */
};

enum oscill_band oscill_band(double c1_nm_per_rad, double zeta);
/* "unstable", "divergent", "severely underdamped", "marginal", ... */
const char *oscill_band_name(enum oscill_band b);
/* One sentence for the user: the band, and under/over the optimum 0.7071. */
const char *oscill_band_advice(enum oscill_band b);

/* ---- releases in a long record --------------------------------------- */

struct oscill_release {
	size_t hold_start, release, end;	/* sample indices; decay = [release, end) */
	double hold_angle_rad;			/* mean angle while held */
	double rest_angle_rad;			/* mean angle after the decay (or NAN) */
};

struct oscill_release_opts {
	double threshold_rad;	/* a hold is at least this far from rest; 0: 3 deg */
	double min_hold_s;	/* 0: 0.3 s */
};

/*
 * Finds releases: a still stretch (min_hold_s long, spread within a few
 * noise standard deviations) at least threshold_rad away from where the
 * model comes to rest, followed by a decay. The decay ends where the model
 * is still again or where the angle departs from the decaying envelope
 * (the operator taking hold). *out is malloc'd (caller frees); *n_out = 0
 * is not an error here (the command says "no release found").
 */
int oscill_find_releases(const double *x, size_t n, double rate_hz,
			 const struct oscill_release_opts *opts,
			 struct oscill_release **out, size_t *n_out, struct ad_error *err);

/*
 * Clipping check for a decay: AD_ERR_RANGE with a message when an
 * extremum sits on a flat run at the record's extreme value lasting more
 * than 8 % of a period (the sensor hit its end of range).
 */
int oscill_check_clipping(const double *x, size_t n, double rate_hz, double freq_hz,
			  double record_min, double record_max, struct ad_error *err);

/*
 * Wind-off coast-down (reference, "Tare"): the model is spun and its rate
 * decays as dW/dt = -a W - b with a = c_mech / I_L (viscous) and
 * b = M_f / I_L (Coulomb). x is the unwrapped angle (rad); local quadratic
 * fits over 0.1 s windows give W and dW/dt, and a regression of dW/dt on
 * W gives a and b (windows until W falls below 5 % of its start).
 */
struct oscill_coast {
	double viscous_per_s, viscous_stderr_per_s;		/* a */
	double coulomb_rad_per_s2, coulomb_stderr_rad_per_s2;	/* b */
	double initial_rate_rad_s;
	size_t n_windows;
};

int oscill_coast_down(const double *x, size_t n, double rate_hz, struct oscill_coast *out,
		      struct ad_error *err);

/* Mean and standard error of v[0..n) (stderr 0 when n < 2). */
void oscill_mean_stderr(const double *v, size_t n, double *mean, double *stderr_out);

#endif
