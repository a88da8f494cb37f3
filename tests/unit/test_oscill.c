/*
 * Unit tests of analysis/oscill.c against known answers: the DTV-1 model
 * of seed 001 / reference/dynamic-stability.md, synthetic decays with
 * known parameters, and the exact finite-record Cramer-Rao bound computed
 * here, independently of the estimator code.
 */
#include "tests/test.h"

#include <stdint.h>
#include <stdlib.h>

#include "analysis/oscill.h"

#define PI 3.14159265358979323846
#define DEG (PI / 180.0)

/* ---- signal generation (independent of oscill.c) ---------------------- */

static uint64_t rng_state;

static double urand(void)
{
	/* splitmix64 */
	uint64_t z = (rng_state += 0x9e3779b97f4a7c15ull);
	z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
	z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
	z ^= z >> 31;
	return ((double)(z >> 11) + 0.5) / 9007199254740992.0;
}

static double grand(void)
{
	return sqrt(-2.0 * log(urand())) * cos(2.0 * PI * urand());
}

struct decay {
	double A, D, w, phi, c;
};

/* Release from theta0 at rest: theta0 e^{-Dt}(cos wd t + D/wd sin wd t). */
static struct decay release(double theta0, double fd_hz, double zeta)
{
	struct decay d;
	double wd = 2 * PI * fd_hz, wn = wd / sqrt(1 - zeta * zeta);
	d.D = zeta * wn;
	d.w = wd;
	d.A = theta0 * wn / wd;
	d.phi = atan2(wd, d.D);
	d.c = 0;
	return d;
}

static double *synth(const struct decay *d, size_t n, double fs, double sigma)
{
	double *x = malloc(n * sizeof(*x));
	for (size_t i = 0; i < n; i++) {
		double t = (double)i / fs;
		x[i] = d->A * exp(-d->D * t) * sin(d->w * t + d->phi) + d->c + sigma * grand();
	}
	return x;
}

/*
 * Exact finite-record CRB (reference): J columns for (A, D, w, phi, c) =
 * [e s, -A t e s, A t e c, A e c, 1]; F = J^T J / sigma^2; bound = diag(F^-1).
 */
static void crb(const struct decay *d, size_t n, double fs, double sigma, double *sd_D,
		double *sd_w)
{
	double F[5][10] = { { 0 } };
	for (size_t i = 0; i < n; i++) {
		double t = (double)i / fs, e = exp(-d->D * t), s = sin(d->w * t + d->phi),
		       c = cos(d->w * t + d->phi);
		double j[5] = { e * s, -d->A * t * e * s, d->A * t * e * c, d->A * e * c, 1 };
		for (int r = 0; r < 5; r++)
			for (int k = 0; k < 5; k++)
				F[r][k] += j[r] * j[k] / (sigma * sigma);
	}
	for (int r = 0; r < 5; r++)
		F[r][5 + r] = 1;
	for (int col = 0; col < 5; col++) {	/* Gauss-Jordan (F is SPD) */
		double p = F[col][col];
		for (int k = 0; k < 10; k++)
			F[col][k] /= p;
		for (int r = 0; r < 5; r++)
			if (r != col) {
				double f = F[r][col];
				for (int k = 0; k < 10; k++)
					F[r][k] -= f * F[col][k];
			}
	}
	*sd_D = sqrt(F[1][6]);
	*sd_w = sqrt(F[2][7]);
}

/* ---- exact inversion: DTV-1 ------------------------------------------- */

TEST(dtv1_exact_inversion)
{
	/* Mandell's DTV-1 at 15 m/s, in his cgs units (V in cm/s) */
	double V = 1500.0;
	double c1 = 0.65 * V * V * 1e-7;	/* dyn cm -> N m */
	double c2 = 10.5 * V * 1e-7;		/* dyn cm s -> N m s */
	double I = 9100.0 * 1e-3 * 1e-4;	/* g cm^2 -> kg m^2 */
	double wn = sqrt(c1 / I), D = c2 / (2 * I), wd = sqrt(wn * wn - D * D);
	struct decay d = release(10 * DEG, wd / (2 * PI), D / wn);
	size_t n = 1600;
	double *x = synth(&d, n, 200.0, 0.0);
	struct oscill_result r;
	struct oscill_coeffs k;
	struct ad_error err = TEST_ERROR;
	struct oscill_coeff_input in = { 0 };

	CHECK_INT(oscill_analyse(x, n, 200.0, NULL, &r, &err), 0);
	in.omega_d_rad_s = r.omega_d_rad_s;
	in.damping_per_s = r.damping_per_s;
	in.inertia_kgm2 = I;
	CHECK_INT(oscill_coefficients(&in, &k, &err), 0);
	/* reference check values: w_n 12.68 rad/s (2.02 Hz), D 0.865 1/s, zeta 0.0683 */
	CHECK_NEAR(k.omega_n_rad_s, 12.68, 0.005);
	CHECK_NEAR(k.natural_freq_hz, 2.02, 0.005);
	CHECK_NEAR(r.damping_per_s, 0.865, 0.0005);
	CHECK_NEAR(k.zeta, 0.0683, 0.00005);
	/* and the coefficients come back exactly */
	CHECK_REL(k.c1_nm_per_rad, 0.146, 0.002);
	CHECK_REL(k.c1_nm_per_rad, c1, 2e-6);
	CHECK_REL(k.c2_nms_per_rad, c2, 2e-6);
	CHECK_REL(k.zeta, c2 / (2 * sqrt(c1 * I)), 2e-6);
	oscill_result_free(&r);
	free(x);
}

/* ---- noise-free records ----------------------------------------------- */

TEST(noise_free_estimators)
{
	const double zetas[] = { 0.02, 0.07, 0.15 };
	for (size_t z = 0; z < 3; z++) {
		double fs = 200, zeta = zetas[z];
		struct decay d = release(10 * DEG, 2.0, zeta);
		/* enough cycles for D T ~ 4.4 (the reference case) */
		size_t n = (size_t)(fs * 4.4 / d.D);
		double *x = synth(&d, n, fs, 0.0), wn = sqrt(d.w * d.w + d.D * d.D);
		struct oscill_result r;
		struct ad_error err = TEST_ERROR;

		CHECK_INT(oscill_analyse(x, n, fs, NULL, &r, &err), 0);
		CHECK_REL(r.omega_d_rad_s, d.w, 1e-6);
		CHECK_REL(r.damping_per_s, d.D, 1e-6);
		CHECK_REL(r.amplitude_rad, d.A, 1e-6);
		CHECK_NEAR(r.offset_rad, 0, 1e-9);
		CHECK_REL(r.logdec.damping_per_s, d.D, 1e-4);
		CHECK_REL(r.logdec.freq_hz, 2.0, 1e-4);
		/*
		 * FFT peak of a release: near w_n (1 - 4 zeta^4), i.e. about
		 * zeta^2/2 above w_d; the reference's Monte-Carlo puts it at
		 * +0.2..0.35 % for zeta 0.07 (0.82..1.43 x zeta^2/2) with a
		 * finite record and phase dependence.
		 */
		double ratio = (r.fft.freq_hz / 2.0 - 1) / (zeta * zeta / 2);
		CHECK_MSG(ratio > 0.8 && ratio < 1.45, "zeta %g: fft offset %.3f x zeta^2/2", zeta, ratio);
		(void)wn;
		CHECK(r.fft.freq_hz > 2.0);
		oscill_result_free(&r);
		free(x);
	}
}

TEST(decimation_is_exact)
{
	/* 10 kHz for a 2 Hz decay: block-averaged to ~64 samples/period */
	double fs = 10000;
	struct decay d = release(10 * DEG, 2.0, 0.07);
	size_t n = (size_t)(fs * 5);
	double *x = synth(&d, n, fs, 0.0);
	struct oscill_result r;
	struct ad_error err = TEST_ERROR;

	CHECK_INT(oscill_analyse(x, n, fs, NULL, &r, &err), 0);
	CHECK(r.decimation > 1);
	CHECK_REL(r.omega_d_rad_s, d.w, 1e-6);
	CHECK_REL(r.damping_per_s, d.D, 1e-6);
	CHECK_REL(r.amplitude_rad, d.A, 1e-6);
	CHECK_NEAR(r.phase_rad, d.phi, 1e-6);
	oscill_result_free(&r);
	free(x);
}

TEST(zero_offset_cancels)
{
	double fs = 200;
	struct decay d = release(10 * DEG, 2.0, 0.07);
	size_t n = 1000;
	double *x;
	struct oscill_result r;
	struct ad_error err = TEST_ERROR;

	d.c = 0.02 * 10 * DEG;	/* 2 % of the release angle */
	x = synth(&d, n, fs, 0.0);
	CHECK_INT(oscill_analyse(x, n, fs, NULL, &r, &err), 0);
	CHECK_REL(r.damping_per_s, d.D, 0.005);
	CHECK_REL(r.logdec.damping_per_s, d.D, 0.005);
	CHECK_NEAR(r.offset_rad, d.c, 1e-8);
	/* the half-cycle formula D = ln(a0/a1)/t would move ~20 %: a0, a1 from zero */
	{
		double a0 = fabs(r.extrema[0].value), a1 = fabs(r.extrema[1].value);
		double dh = log(a0 / a1) / (r.extrema[1].t_s - r.extrema[0].t_s);
		CHECK(fabs(dh / d.D - 1) > 0.1);
	}
	oscill_result_free(&r);
	free(x);
}

/* ---- noisy records against the Cramer-Rao bound ------------------------ */

struct mc {
	double bias_rel, rms, mean_se;
};

static void run_mc(double snr_db, int trials, uint64_t seed, struct mc *nls_D, struct mc *nls_w,
		   struct mc *ld_D, double *crb_D, double *crb_w, int *failures)
{
	double fs = 200;
	size_t n = 1000;	/* 5 s */
	struct decay d = release(10 * DEG, 2.0, 0.07);
	double sigma = d.A / sqrt(2 * pow(10, snr_db / 10));
	double sD = 0, sD2 = 0, sw = 0, sw2 = 0, lD = 0, lD2 = 0, seD = 0, sew = 0, seL = 0;
	int ok = 0, okl = 0;

	rng_state = seed;
	crb(&d, n, fs, sigma, crb_D, crb_w);
	*failures = 0;
	for (int t = 0; t < trials; t++) {
		double *x = synth(&d, n, fs, sigma);
		struct oscill_result r;
		struct ad_error err = TEST_ERROR;
		if (oscill_analyse(x, n, fs, NULL, &r, &err) == 0) {
			double eD = r.damping_per_s - d.D, ew = r.omega_d_rad_s - d.w;
			sD += eD;
			sD2 += eD * eD;
			sw += ew;
			sw2 += ew * ew;
			seD += r.damping_stderr_per_s;
			sew += r.omega_d_stderr_rad_s;
			ok++;
			if (r.logdec.valid) {
				double el = r.logdec.damping_per_s - d.D;
				lD += el;
				lD2 += el * el;
				seL += r.logdec.damping_stderr_per_s;
				okl++;
			}
		} else {
			(*failures)++;
			printf("# %g dB trial %d: %s\n", snr_db, t, err.msg);
		}
		oscill_result_free(&r);
		free(x);
	}
	nls_D->bias_rel = sD / ok / d.D;
	nls_D->rms = sqrt(sD2 / ok);
	nls_D->mean_se = seD / ok;
	nls_w->bias_rel = sw / ok / d.w;
	nls_w->rms = sqrt(sw2 / ok);
	nls_w->mean_se = sew / ok;
	ld_D->bias_rel = okl ? lD / okl / d.D : NAN;
	ld_D->rms = okl ? sqrt(lD2 / okl) : NAN;
	ld_D->mean_se = okl ? seL / okl : NAN;
}

TEST(nls_at_cramer_rao_bound)
{
	const double snrs[] = { 20, 30, 40, 60 };
	for (int s = 0; s < 4; s++) {
		struct mc nD, nw, lD;
		double cD, cw;
		int fails;
		/* more trials at 20 dB so a 0.3 % bias is resolved (std(D)/D ~ 1.9 %) */
		int trials = snrs[s] <= 20 ? 400 : 150;
		run_mc(snrs[s], trials, 1000 + (uint64_t)s, &nD, &nw, &lD, &cD, &cw, &fails);
		CHECK_INT(fails, 0);
		CHECK_MSG(nD.rms <= 1.2 * cD, "%g dB: rms(D) %.4g > 1.2 x CRB %.4g", snrs[s], nD.rms, cD);
		CHECK_MSG(nw.rms <= 1.2 * cw, "%g dB: rms(w) %.4g > 1.2 x CRB %.4g", snrs[s], nw.rms, cw);
		CHECK_MSG(fabs(nD.bias_rel) <= 0.003, "%g dB: NLS D bias %.4f", snrs[s], nD.bias_rel);
		CHECK_MSG(fabs(nw.bias_rel) <= 0.003, "%g dB: NLS w bias %.4f", snrs[s], nw.bias_rel);
		/* and the reported standard error describes the scatter */
		CHECK_MSG(nD.mean_se > 0.8 * nD.rms && nD.mean_se < 1.25 * nD.rms,
			  "%g dB: mean stderr(D) %.4g vs rms %.4g", snrs[s], nD.mean_se, nD.rms);
		CHECK_MSG(nw.mean_se > 0.8 * nw.rms && nw.mean_se < 1.25 * nw.rms,
			  "%g dB: mean stderr(w) %.4g vs rms %.4g", snrs[s], nw.mean_se, nw.rms);
		/* reference: the bound in D is 0.019/0.19/0.59/1.87 % at 60/40/30/20 dB */
		{
			const double ref[] = { 0.0187, 0.0059, 0.0019, 0.00019 };
			struct decay d = release(10 * DEG, 2.0, 0.07);
			CHECK_REL(cD / d.D, ref[s], 0.06);
		}
		if (snrs[s] >= 30) {
			CHECK_MSG(lD.rms <= 7 * cD, "%g dB: logdec rms %.4g > 7 x CRB %.4g", snrs[s], lD.rms, cD);
			CHECK_MSG(fabs(lD.bias_rel) <= 0.02, "%g dB: logdec bias %.4f", snrs[s], lD.bias_rel);
			CHECK_MSG(lD.mean_se > 0.6 * lD.rms && lD.mean_se < 1.6 * lD.rms,
				  "%g dB: logdec stderr %.4g vs rms %.4g", snrs[s], lD.mean_se, lD.rms);
		}
		printf("# %2.0f dB: CRB(D) %.3f %%  NLS rms/CRB %.2f bias %+.3f %%  "
		       "logdec rms/CRB %.2f bias %+.3f %%\n",
		       snrs[s], 100 * cD / release(10 * DEG, 2.0, 0.07).D, nD.rms / cD,
		       100 * nD.bias_rel, lD.rms / cD, 100 * lD.bias_rel);
	}
}

TEST(fft_frequency_stderr_matches_scatter)
{
	double fs = 200, sigma;
	size_t n = 1000;
	struct decay d = release(10 * DEG, 2.0, 0.07);
	double s = 0, s2 = 0, se = 0;
	int trials = 150;

	sigma = d.A / sqrt(2 * pow(10, 40.0 / 10));
	rng_state = 77;
	for (int t = 0; t < trials; t++) {
		double *x = synth(&d, n, fs, sigma);
		struct oscill_method m;
		struct ad_error err = TEST_ERROR;
		CHECK_INT(oscill_fft_frequency(x, n, fs, 0.5, 10, sigma, &m, &err), 0);
		s += m.freq_hz;
		s2 += m.freq_hz * m.freq_hz;
		se += m.freq_stderr_hz;
		free(x);
	}
	{
		double mean = s / trials, sd = sqrt(s2 / trials - mean * mean);
		CHECK_MSG(se / trials > 0.75 * sd && se / trials < 1.33 * sd,
			  "fft stderr %.3g vs scatter %.3g", se / trials, sd);
	}
}

/* ---- Coulomb friction --------------------------------------------------- */

/*
 * Exact piecewise solution with dry friction (equilibrium shifted by
 * Delta against the motion each half cycle), released at rest from theta0.
 */
static double *coulomb_decay(double theta0, double wd, double D, double delta, size_t n,
			     double fs)
{
	double *x = malloc(n * sizeof(*x)), P = theta0, tstart = 0, half = PI / wd;
	int dir = theta0 > 0 ? -1 : 1;	/* moving toward negative first */
	for (size_t i = 0; i < n; i++) {
		double t = (double)i / fs;
		while (t - tstart > half) {
			/* next extreme */
			double cen = -dir * delta, amp = P - cen;
			double r = exp(-D * half);
			P = cen - amp * r;
			tstart += half;
			dir = -dir;
			if (fabs(P) <= delta)	/* sticks */
				dir = 0;
		}
		if (dir == 0) {
			x[i] = P;
			continue;
		}
		double cen = -dir * delta, u = t - tstart;
		x[i] = cen + (P - cen) * exp(-D * u) * (cos(wd * u) + D / wd * sin(wd * u));
	}
	return x;
}

TEST(coulomb_friction_recovered)
{
	double fs = 200, wd = 2 * PI * 2.0, D = 0.3, theta0 = 10 * DEG, delta = 0.01 * theta0;
	size_t n = 1600;
	double *x = coulomb_decay(theta0, wd, D, delta, n, fs);
	struct oscill_result r;
	struct ad_error err = TEST_ERROR;

	CHECK_INT(oscill_analyse(x, n, fs, NULL, &r, &err), 0);
	CHECK(r.coulomb_valid);
	CHECK_REL(r.coulomb_rad, delta, 0.03);
	CHECK_REL(r.coulomb_damping_per_s, D, 0.03);
	/* the viscous-model estimators are inflated (reference: +25..57 %) */
	CHECK(r.damping_per_s > 1.15 * D);
	/* and the early and late thirds disagree */
	CHECK(r.consistency_valid);
	CHECK_MSG(r.inconsistent, "early %g +- %g, late %g +- %g", r.early_damping_per_s,
		  r.early_stderr_per_s, r.late_damping_per_s, r.late_stderr_per_s);
	oscill_result_free(&r);
	free(x);
}

TEST(viscous_only_no_coulomb_no_flag)
{
	double fs = 200;
	struct decay d = release(10 * DEG, 2.0, 0.05);
	size_t n = 2000;
	double sigma = d.A / sqrt(2 * pow(10, 50.0 / 10)), *x;
	struct oscill_result r;
	struct ad_error err = TEST_ERROR;

	rng_state = 5;
	x = synth(&d, n, fs, sigma);
	CHECK_INT(oscill_analyse(x, n, fs, NULL, &r, &err), 0);
	CHECK(r.coulomb_valid);
	CHECK(fabs(r.coulomb_rad) < 3 * r.coulomb_stderr_rad + 1e-5);
	CHECK(r.consistency_valid);
	CHECK(!r.inconsistent);
	oscill_result_free(&r);
	free(x);
}

/* ---- degenerate inputs ------------------------------------------------ */

TEST(degenerate_inputs_fail)
{
	double fs = 200, x[4000];
	struct oscill_result r;
	struct ad_error err = TEST_ERROR;
	size_t n = 800;

	/* constant */
	for (size_t i = 0; i < n; i++)
		x[i] = 0.1;
	CHECK(oscill_analyse(x, n, fs, NULL, &r, &err) < 0);
	oscill_result_free(&r);
	/* pure noise */
	rng_state = 3;
	for (size_t i = 0; i < n; i++)
		x[i] = 0.01 * grand();
	CHECK_INT(oscill_analyse(x, n, fs, NULL, &r, &err), AD_ERR_NUMERIC);
	oscill_result_free(&r);
	/* overdamped: zeta 1.5 from 10 deg */
	{
		double wn = 2 * PI * 2, D = 1.5 * wn, s = sqrt(D * D - wn * wn);
		double l1 = -D + s, l2 = -D - s, th = 10 * DEG;
		for (size_t i = 0; i < n; i++) {
			double t = i / fs;
			x[i] = th * (l2 * exp(l1 * t) - l1 * exp(l2 * t)) / (l2 - l1);
		}
		CHECK_INT(oscill_analyse(x, n, fs, NULL, &r, &err), AD_ERR_NUMERIC);
		CHECK(strstr(err.msg, "overdamped") != NULL);
		oscill_result_free(&r);
	}
	/* too few cycles: one and a half periods */
	{
		struct decay d = release(10 * DEG, 2.0, 0.07);
		double *y = synth(&d, 150, fs, 0.0);
		CHECK_INT(oscill_analyse(y, 150, fs, NULL, &r, &err), AD_ERR_NUMERIC);
		oscill_result_free(&r);
		free(y);
	}
	/* too short */
	CHECK_INT(oscill_analyse(x, 10, fs, NULL, &r, &err), AD_ERR_NUMERIC);
	oscill_result_free(&r);
}

TEST(clipped_sensor_detected)
{
	double fs = 200, lim = 8 * DEG;
	struct decay d = release(10 * DEG, 2.0, 0.07);
	size_t n = 1000;
	double *x = synth(&d, n, fs, 0.0), mn = 1e9, mx = -1e9;
	struct ad_error err = TEST_ERROR;

	for (size_t i = 0; i < n; i++) {
		if (x[i] > lim)
			x[i] = lim;
		if (x[i] < -lim)
			x[i] = -lim;
		mn = fmin(mn, x[i]);
		mx = fmax(mx, x[i]);
	}
	CHECK_INT(oscill_check_clipping(x, n, fs, 2.0, mn, mx, &err), AD_ERR_RANGE);
	CHECK(strstr(err.msg, "clipped") != NULL);
	free(x);
	x = synth(&d, n, fs, 0.0);
	mn = 1e9;
	mx = -1e9;
	for (size_t i = 0; i < n; i++) {
		x[i] = round(x[i] / (0.022 * DEG)) * 0.022 * DEG;	/* 12 bit over 90 deg */
		mn = fmin(mn, x[i]);
		mx = fmax(mx, x[i]);
	}
	CHECK_INT(oscill_check_clipping(x, n, fs, 2.0, mn, mx, &err), 0);
	free(x);
}

/* ---- responses and bands ---------------------------------------------- */

/* RK4 of I a'' + C2 a' + C1 a = M (a(0)=0, a'(0)=rate0): first maximum. */
static void first_peak(double I, double C1, double C2, double M, double rate0, double *peak,
		       double *tpk)
{
	double a = 0, v = rate0, h = 1e-5, t = 0, best = 0, tb = 0;
	for (int i = 0; i < 4000000; i++) {
#define ACC(a_, v_) ((M - C2 * (v_) - C1 * (a_)) / I)
		double k1a = v, k1v = ACC(a, v);
		double k2a = v + h / 2 * k1v, k2v = ACC(a + h / 2 * k1a, v + h / 2 * k1v);
		double k3a = v + h / 2 * k2v, k3v = ACC(a + h / 2 * k2a, v + h / 2 * k2v);
		double k4a = v + h * k3v, k4v = ACC(a + h * k3a, v + h * k3v);
#undef ACC
		a += h / 6 * (k1a + 2 * k2a + 2 * k3a + k4a);
		v += h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
		t += h;
		if (a > best) {
			best = a;
			tb = t;
		}
		if (v < 0 && a < best * 0.5)
			break;
	}
	*peak = best;
	*tpk = tb;
}

TEST(responses_match_integration)
{
	const double zetas[] = { 0.0683, 0.4, 1.0, 2.0 };
	double I = 9.1e-4, C1 = 0.146;
	for (int k = 0; k < 4; k++) {
		struct oscill_responses r;
		struct ad_error err = TEST_ERROR;
		double C2 = 2 * zetas[k] * sqrt(C1 * I), pk, tp;
		CHECK_INT(oscill_responses(I, C1, zetas[k], &r, &err), 0);
		/* impulse H = 1e-3 N m s: initial rate H / I */
		first_peak(I, C1, C2, 0, 1e-3 / I, &pk, &tp);
		CHECK_REL(r.impulse_peak_rad_per_nms * 1e-3, pk, 1e-6);
		CHECK_NEAR(r.impulse_peak_time_s, tp, 2e-5);
		if (zetas[k] < 1) {
			first_peak(I, C1, C2, 0.01, 0, &pk, &tp);
			CHECK_REL(r.step_peak_rad_per_nm * 0.01, pk, 1e-6);
			CHECK_NEAR(r.step_peak_time_s, tp, 2e-5);
		} else {
			CHECK_REL(r.step_peak_rad_per_nm, 1 / C1, 1e-12);
		}
		if (zetas[k] < 0.7071) {
			/* resonance: maximise |1/(C1 - I w^2 + i C2 w)| numerically */
			double best = 0, wb = 0, wn = sqrt(C1 / I);
			for (double w = 0.01 * wn; w < 1.5 * wn; w += 1e-5 * wn) {
				double ar = 1 / hypot(C1 - I * w * w, C2 * w);
				if (ar > best) {
					best = ar;
					wb = w;
				}
			}
			CHECK(r.has_resonance);
			CHECK_REL(r.resonance_rad_s, wb, 2e-5);
			CHECK_REL(r.resonance_ar_rad_per_nm, best, 1e-8);
		} else {
			CHECK(!r.has_resonance);
		}
	}
	{
		struct oscill_responses r;
		struct ad_error err = TEST_ERROR;
		CHECK_INT(oscill_responses(I, -0.1, 0.1, &r, &err), AD_ERR_RANGE);
		CHECK_INT(oscill_responses(I, C1, -0.01, &r, &err), AD_ERR_RANGE);
	}
}

TEST(openrocket_bands)
{
	CHECK_INT(oscill_band(-0.1, 0.1), OSCILL_UNSTABLE);
	CHECK_INT(oscill_band(0.0, 0.1), OSCILL_UNSTABLE);
	CHECK_INT(oscill_band(0.1, 0.0), OSCILL_DIVERGENT);
	CHECK_INT(oscill_band(0.1, -0.01), OSCILL_DIVERGENT);
	CHECK_INT(oscill_band(0.1, 0.019), OSCILL_SEVERE);
	CHECK_INT(oscill_band(0.1, 0.02), OSCILL_MARGINAL);
	CHECK_INT(oscill_band(0.1, 0.0499), OSCILL_MARGINAL);
	CHECK_INT(oscill_band(0.1, 0.0683), OSCILL_UNDERDAMPED);
	CHECK_INT(oscill_band(0.1, 0.7072), OSCILL_OVERDAMPED);
	CHECK_STR(oscill_band_name(OSCILL_SEVERE), "severely underdamped");
}

TEST(coefficients_and_scaling)
{
	struct oscill_coeff_input in = { 0 };
	struct oscill_coeffs k;
	struct ad_error err = TEST_ERROR;
	double I = 9.1e-4, rho = 1.225, V = 15, A = 4.56e-4, dref = 0.0241;

	in.omega_d_rad_s = 12.5;
	in.damping_per_s = 0.8;
	in.omega_d_stderr = 0.01;
	in.damping_stderr = 0.02;
	in.inertia_kgm2 = I;
	in.airspeed_mps = V;
	in.rho_kg_m3 = rho;
	in.ref_area_m2 = A;
	in.ref_length_m = dref;
	CHECK_INT(oscill_coefficients(&in, &k, &err), 0);
	CHECK_REL(k.c1_nm_per_rad, I * (12.5 * 12.5 + 0.64), 1e-14);
	CHECK_REL(k.c2_nms_per_rad, 2 * I * 0.8, 1e-14);
	CHECK_REL(k.k1_m3, k.c1_nm_per_rad / (0.5 * rho * V * V), 1e-14);
	CHECK_REL(k.k2_m4, k.c2_nms_per_rad / (0.5 * rho * V), 1e-14);
	CHECK_REL(k.cm_alpha_per_rad, -k.c1_nm_per_rad / (0.5 * rho * V * V * A * dref), 1e-14);
	/* Cm_q + Cm_alphadot = -2 V C2 / (q A d^2) = -8 I D / (rho V A d^2) */
	CHECK_REL(k.cm_q_sum_per_rad, -2 * V * k.c2_nms_per_rad / (0.5 * rho * V * V * A * dref * dref),
		  1e-12);
	/* propagated errors: C2 linear in D; zeta by finite differences */
	CHECK_REL(k.c2_stderr, 2 * I * 0.02, 1e-12);
	{
		double h = 1e-6, z0 = 0.8 / hypot(12.5, 0.8);
		double dzd = (0.8 + h) / hypot(12.5, 0.8 + h) - z0, dzw = 0.8 / hypot(12.5 + h, 0.8) - z0;
		CHECK_REL(k.zeta_stderr, hypot(dzd / h * 0.02, dzw / h * 0.01), 1e-4);
	}
	in.inertia_kgm2 = 0;
	CHECK_INT(oscill_coefficients(&in, &k, &err), AD_ERR_RANGE);
}

TEST(tare_subtracts_spring)
{
	/* aero C1a, C2a plus a spring k, c: wind on sees both, wind off the spring */
	double I = 9.1e-4, C1a = 0.146, C2a = 1.575e-3, ks = 0.05, cs = 2e-4;
	double wn2_on = (C1a + ks) / I, D_on = (C2a + cs) / (2 * I);
	double wn2_off = ks / I, D_off = cs / (2 * I);
	struct oscill_coeff_input in = { 0 };
	struct oscill_coeffs k;
	struct ad_error err = TEST_ERROR;

	in.omega_d_rad_s = sqrt(wn2_on - D_on * D_on);
	in.damping_per_s = D_on;
	in.inertia_kgm2 = I;
	in.has_tare = 1;
	in.tare_omega_n2 = wn2_off;
	in.tare_damping_per_s = D_off;
	CHECK_INT(oscill_coefficients(&in, &k, &err), 0);
	CHECK_REL(k.c1_nm_per_rad, C1a, 1e-12);
	CHECK_REL(k.c2_nms_per_rad, C2a, 1e-12);
	CHECK_REL(k.zeta, C2a / (2 * sqrt(C1a * I)), 1e-12);
	/* a tare stiffer than the run: no aerodynamic stiffness left */
	in.tare_omega_n2 = 2 * wn2_on;
	CHECK_INT(oscill_coefficients(&in, &k, &err), AD_ERR_RANGE);
}

/* ---- release detection -------------------------------------------------- */

TEST(releases_found)
{
	double fs = 200, th = 10 * DEG, sigma = 0.02 * DEG;
	size_t n = 3 * 12 * 200, truth[3];
	double *x = malloc(n * sizeof(*x));
	struct decay d = release(th, 2.0, 0.08);
	struct oscill_release *rel;
	size_t nrel;
	struct ad_error err = TEST_ERROR;

	rng_state = 9;
	/* three cycles of: 1 s ramp up, 2 s hold, 9 s decay */
	for (int c = 0; c < 3; c++) {
		size_t base = (size_t)c * 12 * 200;
		double sgn = c == 1 ? -1 : 1;
		for (size_t i = 0; i < 200; i++)
			x[base + i] = sgn * th * i / 200.0;
		for (size_t i = 200; i < 600; i++)
			x[base + i] = sgn * th;
		truth[c] = base + 599;
		for (size_t i = 600; i < 2400; i++) {
			double t = (i - 599) / fs;
			x[base + i] = sgn * d.A * exp(-d.D * t) * sin(d.w * t + d.phi);
		}
	}
	for (size_t i = 0; i < n; i++)
		x[i] += sigma * grand();
	CHECK_INT(oscill_find_releases(x, n, fs, NULL, &rel, &nrel, &err), 0);
	CHECK_INT(nrel, 3);
	for (size_t k = 0; k < nrel && k < 3; k++) {
		CHECK(labs((long)rel[k].release - (long)truth[k]) <= 3);
		CHECK_MSG(rel[k].end > rel[k].release + 600, "release %zu end %zu", rel[k].release, rel[k].end);
		CHECK_NEAR(fabs(rel[k].hold_angle_rad), th, 0.05 * DEG);
	}
	free(rel);
	/*
	 * noise so large that everything is "still": any release found must
	 * still have a decay after it (regression: once an index past the end)
	 */
	{
		double *y = malloc(3000 * sizeof(double));
		rng_state = 2;
		for (size_t i = 0; i < 3000; i++)
			y[i] = (i > 200 && i < 600 ? th : 0) + 5 * DEG * urand();
		CHECK_INT(oscill_find_releases(y, 3000, fs, NULL, &rel, &nrel, &err), 0);
		for (size_t k = 0; k < nrel; k++)
			CHECK(rel[k].end > rel[k].release + 1 && rel[k].end <= 3000);
		free(rel);
		free(y);
	}
	/* no hold at all: pure decay from the start -> no release */
	{
		double *y = synth(&d, 1600, fs, 0.0);
		CHECK_INT(oscill_find_releases(y, 1600, fs, NULL, &rel, &nrel, &err), 0);
		CHECK_INT(nrel, 0);
		free(rel);
		free(y);
	}
	free(x);
}

TEST(mean_stderr)
{
	double v[] = { 1, 2, 3, 4 }, m, s;
	oscill_mean_stderr(v, 4, &m, &s);
	CHECK_NEAR(m, 2.5, 1e-15);
	CHECK_NEAR(s, sqrt(5.0 / 3.0 / 4.0), 1e-15);
	oscill_mean_stderr(v, 1, &m, &s);
	CHECK_NEAR(s, 0, 0);
}

TEST(coast_down_viscous_and_coulomb)
{
	/* dW/dt = -a W - b, closed form until it stops; white noise on the angle */
	double fs = 200, a = 0.2, b = 1.0, w0 = 10, ts = log((w0 + b / a) / (b / a)) / a;
	size_t n = 2000;
	double *x = malloc(n * sizeof(*x));
	struct oscill_coast c;
	struct ad_error err = TEST_ERROR;

	rng_state = 17;
	for (size_t i = 0; i < n; i++) {
		double t = fmin((double)i / fs, ts);
		x[i] = (w0 + b / a) / a * (1 - exp(-a * t)) - b / a * t + 1e-4 * grand();
	}
	CHECK_INT(oscill_coast_down(x, n, fs, &c, &err), 0);
	CHECK_REL(c.viscous_per_s, a, 0.01);
	CHECK_REL(c.coulomb_rad_per_s2, b, 0.01);
	CHECK(fabs(c.viscous_per_s - a) < 4 * c.viscous_stderr_per_s + 1e-4);
	/* the first window is centred 0.05 s in */
	CHECK_REL(c.initial_rate_rad_s, (w0 + b / a) * exp(-a * 0.05) - b / a, 1e-3);
	/* not spinning: refused */
	for (size_t i = 0; i < n; i++)
		x[i] = 1e-4 * grand();
	CHECK_INT(oscill_coast_down(x, n, fs, &c, &err), AD_ERR_NUMERIC);
	free(x);
}
