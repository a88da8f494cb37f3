/*
 * oscill_coeff.c - from a decay's frequency and damping to the
 * coefficients, the responses and the stability bands (oscill.h; the
 * formulas of docs/stability.md, after Mandell's analysis of a pivoted
 * model).
 */
#include "analysis/oscill.h"

#include <math.h>
#include <string.h>

#include "analysis/oscill_fit.h"
#include "common/util.h"

/* ---- coefficients ----------------------------------------------------- */

int oscill_coefficients(const struct oscill_coeff_input *in, struct oscill_coeffs *o,
			struct ad_error *err)
{
	double w = in->omega_d_rad_s, D = in->damping_per_s, I = in->inertia_kgm2;
	double sw = in->omega_d_stderr, sd = in->damping_stderr, cv = in->cov_damping_omega;
	double si = in->inertia_stderr_kgm2, wn2, vwn2, vd, cwd, wn, v;

	memset(o, 0, sizeof(*o));
	if (!(I > 0))
		return ad_error_set(err, AD_ERR_RANGE, "inertia must be > 0 kg m^2, got %g", I);
	if (!(w > 0))
		return ad_error_set(err, AD_ERR_RANGE, "damped frequency must be > 0, got %g rad/s", w);
	/*
	 * Work in (w_n^2, D): w_n^2 = w_d^2 + D^2 (exact inversion), with
	 * var(w_n^2) = 4 w^2 sw^2 + 4 D^2 sd^2 + 8 w D cov and
	 * cov(w_n^2, D) = 2 w cov + 2 D sd^2.
	 */
	wn2 = w * w + D * D;
	vwn2 = 4 * w * w * sw * sw + 4 * D * D * sd * sd + 8 * w * D * cv;
	vd = sd * sd;
	cwd = 2 * w * cv + 2 * D * sd * sd;
	if (in->has_tare) {
		wn2 -= in->tare_omega_n2;
		vwn2 += oscill_sq(in->tare_omega_n2_stderr);
		D -= in->tare_damping_per_s;
		vd += oscill_sq(in->tare_damping_stderr);
		if (!(wn2 > 0))
			return ad_error_set(err, AD_ERR_RANGE,
					    "after the tare the aerodynamic stiffness is not positive "
					    "(w_n^2 on - off = %.4g rad^2/s^2): unstable or the tare is wrong",
					    wn2);
	}
	if (vwn2 < 0)
		vwn2 = 0;
	wn = sqrt(wn2);
	o->damping_per_s = D;
	o->damping_stderr = sqrt(vd);
	o->omega_n_rad_s = wn;
	o->omega_n_stderr = sqrt(vwn2) / (2 * wn);
	o->natural_freq_hz = wn / (2 * AD_PI);
	o->natural_freq_stderr_hz = o->omega_n_stderr / (2 * AD_PI);
	if (wn2 > D * D) {
		double wd = sqrt(wn2 - D * D);
		/* d wd = (d wn2 - 2 D dD) / (2 wd) */
		v = (vwn2 + 4 * D * D * vd - 4 * D * cwd) / (4 * wd * wd);
		o->damped_freq_hz = wd / (2 * AD_PI);
		o->damped_freq_stderr_hz = sqrt(v > 0 ? v : 0) / (2 * AD_PI);
	}
	/* zeta = D / sqrt(wn2): dz/dD = 1/wn, dz/dwn2 = -D / (2 wn^3) */
	o->zeta = D / wn;
	{
		double gd = 1 / wn, gq = -D / (2 * wn2 * wn);
		v = gd * gd * vd + gq * gq * vwn2 + 2 * gd * gq * cwd;
		o->zeta_stderr = sqrt(v > 0 ? v : 0);
	}
	/* C1 = I (w_d^2 + D^2); C2 = 2 I D (reference: exact inversion) */
	o->c1_nm_per_rad = I * wn2;
	o->c1_stderr = sqrt(I * I * vwn2 + oscill_sq(wn2 * si));
	o->c2_nms_per_rad = 2 * I * D;
	o->c2_stderr = sqrt(4 * I * I * vd + oscill_sq(2 * D * si));
	if (in->airspeed_mps > 0 && in->rho_kg_m3 > 0) {
		double V = in->airspeed_mps, rho = in->rho_kg_m3, q = 0.5 * rho * V * V;
		o->has_k = 1;
		o->k1_m3 = o->c1_nm_per_rad / q;
		o->k1_stderr = o->c1_stderr / q;
		o->k2_m4 = o->c2_nms_per_rad / (0.5 * rho * V);
		o->k2_stderr = o->c2_stderr / (0.5 * rho * V);
		if (in->ref_area_m2 > 0 && in->ref_length_m > 0) {
			double A = in->ref_area_m2, d = in->ref_length_m;
			o->has_cm = 1;
			o->cm_alpha_per_rad = -o->c1_nm_per_rad / (q * A * d);
			o->cm_alpha_stderr = o->c1_stderr / (q * A * d);
			/* -8 I D / (rho V A d^2) = -2 V C2 / (q A d^2) */
			o->cm_q_sum_per_rad = -8 * I * D / (rho * V * A * d * d);
			o->cm_q_sum_stderr = 4 * o->c2_stderr / (rho * V * A * d * d);
			o->reduced_frequency = wn * d / (2 * V);
		}
	}
	return 0;
}

/*
 * Seed 001, Problems 2-4. Impulse H into a rocket at rest (eq 22: rate
 * H/I_L at t = 0):
 *  underdamped  alpha = H/(I w_d) e^{-Dt} sin(w_d t); alpha' = 0 where
 *               tan(w_d t) = w_d / D, so t* = atan(w_d/D) / w_d and, as
 *               sin(w_d t*) = w_d / w_n there, alpha* = H/(I w_n) e^{-D t*}
 *               (eq 25 and its time of occurrence);
 *  critical     alpha = (H/I) t e^{-Dt}: t* = 1/D, alpha* = H/(I D e) (eq 28);
 *  overdamped   alpha = (H/I)(e^{-t/tau1} - e^{-t/tau2}) / (1/tau2 - 1/tau1):
 *               t* = tau1 tau2 ln(tau1/tau2) / (tau1 - tau2) (eq 32).
 */
int oscill_responses(double I, double C1, double zeta, struct oscill_responses *o,
		     struct ad_error *err)
{
	double wn, D;

	memset(o, 0, sizeof(*o));
	if (!(I > 0) || !(C1 > 0))
		return ad_error_set(err, AD_ERR_RANGE,
				    "responses need I_L > 0 and C1 > 0 (statically stable), got %g, %g",
				    I, C1);
	if (!(zeta >= 0))
		return ad_error_set(err, AD_ERR_RANGE,
				    "responses need zeta >= 0 (zeta %g: divergent)", zeta);
	wn = sqrt(C1 / I);
	D = zeta * wn;
	o->step_final_rad_per_nm = 1.0 / C1;
	o->impulse_rate_rad_s_per_nms = 1.0 / I;
	if (zeta < OSCILL_ZETA_OPTIMUM) {
		o->has_resonance = 1;
		o->resonance_rad_s = wn * sqrt(1 - 2 * zeta * zeta);
		o->resonance_ar_rad_per_nm = zeta > 0 ? 1.0 / (2 * C1 * zeta * sqrt(1 - zeta * zeta))
						      : INFINITY;
	}
	if (zeta < 1) {
		double wd = wn * sqrt(1 - zeta * zeta);
		o->step_peak_rad_per_nm = (1.0 / C1) * (1 + exp(-AD_PI * zeta / sqrt(1 - zeta * zeta)));
		o->step_peak_time_s = AD_PI / wd;
		o->impulse_peak_time_s = (zeta > 0 ? atan(wd / D) : AD_PI / 2) / wd;
		o->impulse_peak_rad_per_nms = exp(-D * o->impulse_peak_time_s) / (I * wn);
	} else if (zeta == 1) {
		o->step_peak_rad_per_nm = 1.0 / C1;
		o->step_peak_time_s = INFINITY;
		o->impulse_peak_time_s = 1.0 / D;
		o->impulse_peak_rad_per_nms = 1.0 / (I * D * exp(1.0));
	} else {
		double r = sqrt(D * D - wn * wn), tau1 = 1.0 / (D - r), tau2 = 1.0 / (D + r), t;
		o->step_peak_rad_per_nm = 1.0 / C1;
		o->step_peak_time_s = INFINITY;
		t = tau1 * tau2 * log(tau1 / tau2) / (tau1 - tau2);
		o->impulse_peak_time_s = t;
		o->impulse_peak_rad_per_nms = (exp(-t / tau1) - exp(-t / tau2)) /
					      (I * (1.0 / tau2 - 1.0 / tau1));
	}
	return 0;
}

enum oscill_band oscill_band(double c1, double zeta)
{
	if (!(c1 > 0))
		return OSCILL_UNSTABLE;
	if (!(zeta > 0))
		return OSCILL_DIVERGENT;
	if (zeta < OSCILL_ZETA_SEVERE)
		return OSCILL_SEVERE;
	if (zeta < OSCILL_ZETA_MARGINAL)
		return OSCILL_MARGINAL;
	if (zeta < OSCILL_ZETA_OPTIMUM)
		return OSCILL_UNDERDAMPED;
	return OSCILL_OVERDAMPED;
}

const char *oscill_band_name(enum oscill_band b)
{
	static const char *const names[] = {
		"unstable", "divergent", "severely underdamped", "marginal", "underdamped",
		"overdamped",
	};
	return (unsigned)b < AD_ARRAY_SIZE(names) ? names[b] : "?";
}

const char *oscill_band_advice(enum oscill_band b)
{
	switch (b) {
	case OSCILL_UNSTABLE:
		return "no restoring moment (C1 <= 0): statically unstable, redesign";
	case OSCILL_DIVERGENT:
		return "zeta <= 0: oscillations grow, dynamically unstable";
	case OSCILL_SEVERE:
		return "zeta < 0.02: severely underdamped, oscillations persist for many cycles";
	case OSCILL_MARGINAL:
		return "0.02 <= zeta < 0.05: marginal damping";
	case OSCILL_UNDERDAMPED:
		return "underdamped (0.05 <= zeta < 0.7071: no OpenRocket warning; below Mandell's optimum 0.7071): oscillates but settles";
	case OSCILL_OVERDAMPED:
		return "at or above the optimum 0.7071: sluggish return, overdamped side";
	}
	return "?";
}
