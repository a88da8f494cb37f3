/*
 * Unit tests of analysis/stand.c, the stand's dynamics taken out, on
 * known answers: the zero-phase Butterworth against its closed-form
 * response; a known curve through the simulator's exact discretisation
 * of x'' + 2 zeta w x' + w^2 x = w^2 F (daq/sim_stand.c: the matrix
 * exponential over each sample of an input linear between samples),
 * inverted back to the curve; the noise amplification against its closed
 * form; the tap test's f_n and zeta against the known decay at stated
 * SNR, with the Cramer-Rao bound of reference/dynamic-stability.md; and
 * the whole analysis (thrust_analyse, thrust_export) of simulated fires
 * of real curves on a lightly damped stand against the motor's own
 * curve.
 */
#include "tests/test.h"

#include <stdint.h>
#include <stdlib.h>

#include "analysis/stand.h"
#include "analysis/thrust.h"
#include "common/log.h"
#include "common/format/motor.h"
#include "common/util.h"
#include "daq/device.h"

/* The default simulated stand's cell: 98.0665 N per V (docs/sim.md). */
#define SIM_N_PER_V 98.0665

static unsigned long long rng = 31337;
static double uni(void)
{
	rng = rng * 6364136223846793005ULL + 1442695040888963407ULL;
	return ((double)(rng >> 11) + 0.5) / 9007199254740992.0;
}
static double gauss(void)
{
	return sqrt(-2 * log(uni())) * cos(2 * AD_PI * uni());
}

/*
 * A record of the simulated stand (the device API, speed=max): the load
 * cell's channel in newtons at t = k / rate, the motor fired at scan 0
 * (ignition at the sim's igniter delay, 0.3 s). Returns the samples.
 */
static size_t sim_stand_cell(const char *opts, double n_per_v, double rate, double dur_s,
			     double **t, double **f)
{
	struct ad_error err = TEST_ERROR;
	struct daq_device *dev = NULL;
	struct daq_channel_req ch = { "thrust", -1, 0, 0, DAQ_AREF_DIFF };
	struct daq_stream_config cfg = { 0 };
	struct daq_channel_info info;
	char uri[1024];
	uint64_t scan = 0;
	size_t n = (size_t)(dur_s * rate), got = 0;
	uint32_t *buf = malloc(n * sizeof(uint32_t));
	double rr;

	*t = *f = NULL;
	snprintf(uri, sizeof(uri), "sim:stand?speed=max&%s", opts);
	if (daq_open(uri, &dev, &err) != 0) {
		CHECK_MSG(0, "%s: %s", uri, err.msg);
		free(buf);
		return 0;
	}
	cfg.rate_hz = rate;
	cfg.n_channels = 1;
	cfg.channels = &ch;
	cfg.n_scans = n;
	CHECK_INT(daq_stream_configure(dev, &cfg, &err), 0);
	CHECK_INT(daq_channel_info(dev, 0, &info), 0);
	CHECK_INT(daq_stream_start(dev, &err), 0);
	CHECK_INT(daq_fire(dev, &scan, &err), 0);
	CHECK_INT(scan, 0);
	while (got < n) {
		long r = daq_stream_read(dev, buf + got, n - got, 1000, &err);
		if (r <= 0)
			break;
		got += (size_t)r;
	}
	rr = daq_rate_hz(dev);
	*t = malloc(got * sizeof(double));
	*f = malloc(got * sizeof(double));
	for (size_t i = 0; i < got; i++) {
		(*t)[i] = (double)i / rr;
		(*f)[i] = daq_raw_to_range(&info.conv, buf[i]) * n_per_v;
	}
	daq_close(dev);
	free(buf);
	return got;
}

static size_t sim_stand(const char *opts, double rate, double dur_s, double **t, double **f)
{
	return sim_stand_cell(opts, SIM_N_PER_V, rate, dur_s, t, f);
}

/* The sim's igniter delay (docs/sim.md): ignition 0.3 s after the fire. */
#define SIM_IGNITION_S 0.3

/* ---- the low-pass --------------------------------------------------------- */

/*
 * The bilinear transform maps the analogue Butterworth exactly, with
 * the frequency warped: |H(f)|^2 = 1 / (1 + (tan(pi f/fs) / tan(pi fc/fs))^4)
 * for one pass, so forward and backward give that gain (amplitude) and
 * no phase. Sines at 0.3, 1 and 2 fc through it: amplitude within 1e-4
 * of that (exactly 1/2 at fc), phase within 1e-4 rad of 0, read by a
 * single-bin DFT over whole periods in the middle of the record. A
 * straight line passes unchanged to the ends (the point reflection and
 * the steady-state start).
 */
TEST(lowpass_zero_phase_closed_form)
{
	double fs = 5000, fc = 200, rel[] = { 0.25, 1.0, 2.0 };
	size_t n = 50000;
	double *x = malloc(n * sizeof(double));

	for (size_t q = 0; q < 3; q++) {
		double f = rel[q] * fc, re = 0, im = 0, want, amp, ph;
		double u = tan(AD_PI * f / fs) / tan(AD_PI * fc / fs);
		size_t i0 = 20000, m = 10000;	/* whole periods of 50, 200, 400 Hz */
		for (size_t i = 0; i < n; i++)
			x[i] = sin(2 * AD_PI * f * (double)i / fs);
		CHECK_INT(stand_lowpass(x, n, fs, fc, NULL), 0);
		for (size_t i = i0; i < i0 + m; i++) {
			double w = 2 * AD_PI * f * (double)i / fs;
			re += x[i] * sin(w);
			im += x[i] * cos(w);
		}
		amp = 2 * hypot(re, im) / (double)m;
		ph = atan2(im, re);
		want = 1 / (1 + u * u * u * u);
		CHECK_NEAR(amp, want, 1e-4);
		CHECK_NEAR(ph, 0, 1e-4);
		if (rel[q] == 1.0)
			CHECK_NEAR(want, 0.5, 1e-12);
	}
	for (size_t i = 0; i < n; i++)
		x[i] = 3.0 + 7.0 * (double)i / fs;
	CHECK_INT(stand_lowpass(x, n, fs, fc, NULL), 0);
	for (size_t i = 0; i < n; i++)
		CHECK_MSG(fabs(x[i] - (3.0 + 7.0 * (double)i / fs)) <= 1e-7, "sample %zu: %.12g", i,
			  x[i]);
	free(x);
}

TEST(lowpass_and_model_checked)
{
	double x[16] = { 0 }, y[16];
	struct stand_model m = { 90, 0.02 };
	struct ad_error err = TEST_ERROR;

	CHECK_INT(stand_lowpass(x, 16, 1000, 460, &err), AD_ERR_ARG);
	CHECK(strstr(err.msg, "0.45") != NULL);
	CHECK_INT(stand_lowpass(x, 3, 1000, 100, &err), AD_ERR_ARG);
	CHECK_INT(stand_compensate(x, 16, 300, &m, 0, y, NULL, &err), AD_ERR_ARG);
	CHECK_MSG(strstr(err.msg, "sample at least 360 Hz") != NULL, "%s", err.msg);
	m.damping_ratio = -0.1;
	CHECK_INT(stand_compensate(x, 16, 5000, &m, 0, y, NULL, &err), AD_ERR_ARG);
	m.damping_ratio = 0.02;
	m.natural_frequency_hz = 0;
	CHECK_INT(stand_compensate(x, 16, 5000, &m, 0, y, NULL, &err), AD_ERR_ARG);
	CHECK_NEAR(stand_lowpass_default_hz(90, 5000), STAND_LOWPASS_REL * 90, 1e-12);
	CHECK_NEAR(stand_lowpass_default_hz(900, 5000), STAND_LOWPASS_MAX_RATE_REL * 5000, 1e-12);
}

/* ---- the inversion ------------------------------------------------------ */

/*
 * A known curve through the exact stand and back: the G80T (sharp 13 ms
 * rise) and a synthetic trapezoid through the simulator's stand, no
 * noise, a 24-bit ADC. Inverting and low-passing commute, so the
 * compensated record is the true curve low-passed at the same cut-off:
 * within 0.03 % of the peak at 90 Hz, zeta 0.02 (5 kHz), 0.25 % on a
 * 30 Hz stand; the raw record is off by 11 % (ringing). The peak of the
 * compensated curve is the low-passed curve's.
 */
TEST(inversion_recovers_curve_through_exact_stand)
{
	static const struct {
		const char *motor;
		double fn, zeta, rate, tol_rel;
	} c[] = {
		{ "motors/AeroTech_G80T.eng", 90, 0.02, 5000, 3e-4 },
		{ "motors/AeroTech_G80T.eng", 90, 0.02, 10000, 1e-4 },
		{ "motors/AeroTech_G80T.eng", 30, 0.01, 5000, 2.5e-3 },
		{ "motors/AeroTech_G80T.eng", 250, 0.05, 5000, 1e-3 },
		{ "trapezoid", 120, 0.03, 5000, 5e-4 },
	};
	const char *trap = test_tmp_path("trapezoid.eng");

	test_write_file(trap, "TRAP 29 124 0 0.05 0.1 X\n0.010 80\n0.300 100\n0.800 60\n"
			      "0.820 0\n");
	for (size_t q = 0; q < AD_ARRAY_SIZE(c); q++) {
		char opts[512];
		struct motor_curve m;
		struct stand_model sm = { c[q].fn, c[q].zeta };
		double *t, *f, *F, *x, fc, pk = 0, worst = 0, raw = 0, cpk = 0, lpk = 0;
		const char *path = strcmp(c[q].motor, "trapezoid") ? test_fixture(c[q].motor) : trap;
		size_t n;

		motor_curve_init(&m);
		CHECK_INT(motor_read_eng(path, 0, &m, NULL, NULL), 0);
		snprintf(opts, sizeof(opts), "motor=%s&fn_hz=%g&zeta=%g&bits=24&hum_v=0", path,
			 c[q].fn, c[q].zeta);
		n = sim_stand(opts, c[q].rate, 2.5, &t, &f);
		F = malloc(n * sizeof(double));
		x = malloc(n * sizeof(double));
		for (size_t i = 0; i < n; i++) {
			F[i] = motor_thrust_at(&m, t[i] - SIM_IGNITION_S);
			pk = F[i] > pk ? F[i] : pk;
			raw = fmax(raw, fabs(f[i] - F[i]));
		}
		CHECK_INT(stand_compensate(f, n, c[q].rate, &sm, 0, x, &fc, NULL), 0);
		CHECK_NEAR(fc, STAND_LOWPASS_REL * c[q].fn, 1e-9);
		CHECK_INT(stand_lowpass(F, n, c[q].rate, fc, NULL), 0);
		for (size_t i = 0; i < n; i++) {
			worst = fmax(worst, fabs(x[i] - F[i]));
			cpk = fmax(cpk, x[i]);
			lpk = fmax(lpk, F[i]);
		}
		printf("  # %s through %g Hz, zeta %g at %g Hz: compensated - low-passed curve "
		       "%.4f N (%.3f %% of the peak), raw %.3f N; peak %.4f N (low-passed %.4f, "
		       "true %.4f)\n", c[q].motor, c[q].fn, c[q].zeta, c[q].rate, worst,
		       100 * worst / pk, raw, cpk, lpk, pk);
		CHECK_MSG(worst <= c[q].tol_rel * pk, "%s %g Hz: %.4g N", c[q].motor, c[q].fn, worst);
		CHECK_NEAR(cpk, lpk, c[q].tol_rel * pk);
		CHECK(raw > 10 * worst);
		motor_curve_free(&m);
		free(t);
		free(f);
		free(F);
		free(x);
	}
}

/*
 * Noise amplification: white noise of unit standard deviation through
 * the compensation. Against stand_noise_gain (the exact discrete
 * response by Parseval): within 3 % at 5 kHz (the sampling error of the
 * standard deviation of 200 000 samples of noise band-limited to fc is
 * under 1 %). Against the closed form of the continuous filter and
 * inversion, for fc << fs: with u = f / fc, a = fc / f_n,
 *   sigma_out^2 / sigma^2 = (2 fc / fs) int_0^inf (1 - (a u)^2)^2 + (2 zeta a u)^2
 *                                                   / (1 + u^4)^2 du
 *                        = (2 fc / fs) (pi / (8 sqrt 2)) (3 + (4 zeta^2 - 2) a^2 + a^4),
 * from int_0^inf u^(s-1) / (1 + u^4)^2 du = (1/4)(1 - s/4) pi / sin(pi s / 4):
 * 3 pi / (8 sqrt 2), pi / (8 sqrt 2), pi / (8 sqrt 2) for s = 1, 3, 5.
 * At 50 kHz the discrete gain is within 0.5 % of it (the central
 * differences' and the warping's errors scale as (f / fs)^2); at 5 kHz
 * it lies 2-8 % below it.
 */
TEST(noise_amplification_closed_form)
{
	static const double rel[] = { 1.5, 2.5, 3.0 };
	struct stand_model m = { 90, 0.02 };
	size_t n = 200000;
	double *x = malloc(n * sizeof(double)), *y = malloc(n * sizeof(double));

	rng = 1234;
	for (size_t i = 0; i < n; i++)
		x[i] = gauss();
	for (size_t q = 0; q < AD_ARRAY_SIZE(rel); q++) {
		double fc = rel[q] * m.natural_frequency_hz, s2 = 0, a = rel[q], z = m.damping_ratio;
		double closed = sqrt(2 * fc / 50000 * AD_PI / (8 * sqrt(2.0)) *
				     (3 + (4 * z * z - 2) * a * a + a * a * a * a));
		CHECK_INT(stand_compensate(x, n, 5000, &m, fc, y, NULL, NULL), 0);
		for (size_t i = 1000; i < n - 1000; i++)
			s2 += y[i] * y[i];
		CHECK_REL(sqrt(s2 / (double)(n - 2000)), stand_noise_gain(&m, fc, 5000), 0.03);
		CHECK_REL(stand_noise_gain(&m, fc, 50000), closed, 0.005);
		printf("  # fc %.1f f_n: noise gain %.4f at 5 kHz (measured %.4f), %.4f at 50 kHz "
		       "(closed form %.4f)\n", a, stand_noise_gain(&m, fc, 5000),
		       sqrt(s2 / (double)(n - 2000)), stand_noise_gain(&m, fc, 50000), closed);
	}
	/* measured at 50 kHz too (a million samples) */
	{
		size_t n5 = 1000000;
		double *x5 = malloc(n5 * sizeof(double)), *y5 = malloc(n5 * sizeof(double)), s2 = 0;
		double fc = 2.5 * 90, a = 2.5, z = 0.02;
		double closed = sqrt(2 * fc / 50000 * AD_PI / (8 * sqrt(2.0)) *
				     (3 + (4 * z * z - 2) * a * a + a * a * a * a));
		for (size_t i = 0; i < n5; i++)
			x5[i] = gauss();
		CHECK_INT(stand_compensate(x5, n5, 50000, &m, fc, y5, NULL, NULL), 0);
		for (size_t i = 10000; i < n5 - 10000; i++)
			s2 += y5[i] * y5[i];
		CHECK_REL(sqrt(s2 / (double)(n5 - 20000)), closed, 0.03);
		free(x5);
		free(y5);
	}
	free(x);
	free(y);
}

/* ---- the tap test ------------------------------------------------------ */

/*
 * A knock's free decay x = A e^{-Dt} sin(w_d t) (the impulse response) on
 * a 2.0 N zero, 0.2 s of quiet before it, 1.3 s recorded at 5 kHz;
 * f_n = 90 Hz, zeta = 0.02 (D = 11.31 /s, w_d = 565.4 rad/s); white noise
 * at SNR0 = A^2 / (2 sigma^2) of 60, 40, 30 and 20 dB, 20 noise
 * sequences each. The Cramer-Rao bound (reference/dynamic-stability.md):
 * std(D) / D = sqrt(8 D dt / SNR0), 0.043 / 0.13 / 0.43 / 1.35 % at
 * 60 / 40 / 30 / 20 dB, and zeta's relative precision is D's; f_n's is
 * zeta times it. Checked: the mean error of zeta within 3 standard errors
 * of the mean plus 0.3 % (bias), its spread within 1.5 x the bound, f_n
 * within 0.01 % + 4 bounds; the reported standard errors within a factor
 * 1.5 of the spread.
 */
TEST(tap_test_recovers_fn_zeta_at_stated_snr)
{
	static const double snr_db[] = { 60, 40, 30, 20 };
	const double fs = 5000, fn = 90, zeta = 0.02, A = 5.0;
	const double wn = 2 * AD_PI * fn, D = zeta * wn, wd = wn * sqrt(1 - zeta * zeta);
	size_t n = (size_t)(1.5 * fs), i0 = (size_t)(0.2 * fs);
	double *x = malloc(n * sizeof(double));

	for (size_t q = 0; q < AD_ARRAY_SIZE(snr_db); q++) {
		double snr0 = pow(10, snr_db[q] / 10), sigma = A / sqrt(2 * snr0);
		double crb = sqrt(8 * D / fs / snr0), ez = 0, ez2 = 0, ef = 0, ef2 = 0, se = 0;
		int trials = 20;
		for (int k = 0; k < trials; k++) {
			struct stand_fit fit;
			struct ad_error err = TEST_ERROR;
			double e;
			rng = 1000 * q + (unsigned)k + 1;
			for (size_t i = 0; i < n; i++) {
				double tt = (double)(i - i0) / fs;
				x[i] = 2.0 + (i >= i0 ? A * exp(-D * tt) * sin(wd * tt) : 0) + sigma * gauss();
			}
			if (stand_tap_test(x, n, fs, &fit, &err) != 0) {
				CHECK_MSG(0, "%g dB, trial %d: %s", snr_db[q], k, err.msg);
				continue;
			}
			e = fit.model.damping_ratio / zeta - 1;
			ez += e;
			ez2 += e * e;
			e = fit.model.natural_frequency_hz / fn - 1;
			ef += e;
			ef2 += e * e;
			se += fit.damping_ratio_stderr / zeta;
		}
		ez /= trials;
		ef /= trials;
		se /= trials;
		double sz = sqrt(fmax(ez2 / trials - ez * ez, 0)), sf = sqrt(fmax(ef2 / trials - ef * ef, 0));
		printf("  # tap test at %2.0f dB: zeta %+.3f %% +- %.3f %% (bound %.3f %%, reported "
		       "%.3f %%), f_n %+.4f %% +- %.4f %%\n", snr_db[q], 100 * ez, 100 * sz,
		       100 * crb, 100 * se, 100 * ef, 100 * sf);
		CHECK_MSG(fabs(ez) <= 3 * sz / sqrt(trials) + 0.003, "%g dB: zeta bias %.3g", snr_db[q], ez);
		CHECK_MSG(sz <= 1.5 * crb, "%g dB: zeta spread %.3g, bound %.3g", snr_db[q], sz, crb);
		CHECK_MSG(fabs(ef) <= 1e-4 + 4 * zeta * crb, "%g dB: f_n off %.3g", snr_db[q], ef);
		CHECK_MSG(se <= 1.5 * sz && sz <= 1.5 * se, "%g dB: reported %.3g, spread %.3g",
			  snr_db[q], se, sz);
	}
	free(x);
}

/*
 * A knock through the simulator's stand: a 1 ms, 20 N triangle of force
 * (written as a motor curve) on a 90 Hz, zeta 0.02 stand with the 50 kgf
 * rig's noise (1 mV = 0.1 N rms and 0.2 N of 50 Hz hum): f_n within 0.1 %,
 * zeta within 5 %. A record without a knock is refused.
 */
TEST(tap_test_through_simulated_stand)
{
	const char *knock = test_tmp_path("knock.eng");
	char opts[512];
	double *t, *f;
	struct stand_fit fit;
	struct ad_error err = TEST_ERROR;
	size_t n;

	test_write_file(knock, "KNOCK 29 124 0 0.001 0.1 X\n0.0005 20\n0.001 0\n");
	snprintf(opts, sizeof(opts), "motor=%s&fn_hz=90&zeta=0.02&noise_v=0.001&hum_v=0.002",
		 knock);
	n = sim_stand(opts, 5000, 2.0, &t, &f);
	CHECK_MSG(stand_tap_test(f, n, 5000, &fit, &err) == 0, "%s", err.msg);
	printf("  # knock through the sim: f_n %.4f Hz (+- %.4f), zeta %.5f (+- %.5f), %.1f dB\n",
	       fit.model.natural_frequency_hz, fit.natural_frequency_stderr_hz,
	       fit.model.damping_ratio, fit.damping_ratio_stderr, fit.snr_db);
	CHECK_REL(fit.model.natural_frequency_hz, 90, 1e-3);
	CHECK_REL(fit.model.damping_ratio, 0.02, 0.05);
	CHECK_NEAR((double)fit.start / 5000, SIM_IGNITION_S, 0.005);
	free(t);
	free(f);
	/* nobody knocked: a record of noise alone */
	n = 10000;
	f = malloc(n * sizeof(double));
	rng = 8;
	for (size_t i = 0; i < n; i++)
		f[i] = 0.1 * gauss();
	CHECK_INT(stand_tap_test(f, n, 5000, &fit, &err), AD_ERR_NUMERIC);
	CHECK_MSG(strstr(err.msg, "no free decay") != NULL, "%s", err.msg);
	free(f);
}

/*
 * The stand from the fire: the ringing after the G80T's ignition on a
 * 90 Hz stand at zeta 0.01, 0.02, 0.05 (5 kHz, the 50 kgf rig's noise and
 * hum). stand_ring_damping on the damped frequency: zeta within 15 %
 * (measured +4, +6, +13 %: the shorter the decay, the more the curve's
 * own corners after the rise weigh in the fit), f_n within 1 %.
 */
TEST(ring_damping_from_fire)
{
	static const double zetas[] = { 0.01, 0.02, 0.05 };

	for (size_t q = 0; q < AD_ARRAY_SIZE(zetas); q++) {
		char opts[512];
		double *t, *f, fd = 90 * sqrt(1 - zetas[q] * zetas[q]), base = 0;
		struct stand_fit fit;
		struct ad_error err = TEST_ERROR;
		size_t n, ii = (size_t)(SIM_IGNITION_S * 5000), quiet = (size_t)(0.25 * 5000);

		snprintf(opts, sizeof(opts), "motor=%s&fn_hz=90&zeta=%g&noise_v=0.001&hum_v=0.002",
			 test_fixture("motors/AeroTech_G80T.eng"), zetas[q]);
		n = sim_stand(opts, 5000, 2.5, &t, &f);
		for (size_t i = 0; i < quiet; i++)
			base += f[i] / (double)quiet;
		for (size_t i = 0; i < n; i++)
			f[i] -= base;
		CHECK_MSG(stand_ring_damping(f, n, 5000, fd, ii + (size_t)(2 * 5000 / fd),
					     ii + (size_t)(1.68 * 5000), quiet, &fit, &err) == 0,
			  "%s", err.msg);
		printf("  # G80T fire on 90 Hz, zeta %.2f: zeta %.5f (+- %.5f), f_n %.3f Hz, "
		       "%.1f dB over %.3f s\n", zetas[q], fit.model.damping_ratio,
		       fit.damping_ratio_stderr, fit.model.natural_frequency_hz, fit.snr_db,
		       (double)(fit.end - fit.start) / 5000);
		CHECK_REL(fit.model.damping_ratio, zetas[q], 0.15);
		CHECK_REL(fit.model.natural_frequency_hz, 90, 0.01);
		free(t);
		free(f);
	}
}

/* ---- the accuracy of the analysis on the simulator ----------------------- */

struct fire_case {
	const char *motor;	/* fixture */
	const char *cell;	/* sim options of the cell (with its noise) */
	double n_per_v;
};

/* The 50 kgf rig's cell, noise, hum and drift; the 2000 lbf rig's for the
 * M1297W (rigs/stand-50kgf.rig, rigs/stand-2000lbf.rig). */
static const struct fire_case fires[] = {
	{ "motors/AeroTech_G80T.eng", "noise_v=0.001&hum_v=0.002&drift_v_per_s=0.0001&seed=1",
	  SIM_N_PER_V },
	{ "motors/AeroTech_F32T.eng", "noise_v=0.001&hum_v=0.002&drift_v_per_s=0.0001&seed=1",
	  SIM_N_PER_V },
	{ "motors/AeroTech_J125W.eng", "noise_v=0.001&hum_v=0.002&drift_v_per_s=0.0001&seed=1",
	  SIM_N_PER_V },
	{ "motors/AeroTech_M1297W.eng",
	  "sens_mv_per_v=3&capacity_n=8896.4432305&gain=150&noise_v=0.0005&hum_hz=60&hum_v=0.001&"
	  "drift_v_per_s=5e-5&seed=7", 8896.4432305 / 4.5 },
};

struct fire_check {
	double peak_err, raw_peak_err;	/* of the motor's peak */
	double worst_point;		/* largest |export - true| / true peak */
	double impulse_err, burn_err;	/* export against the reported */
	double file_impulse_err, file_burn_err;	/* reported against the motor file */
	size_t points;
};

/*
 * Fires fc's motor on a stand of fn_hz, zeta (5 kHz, 1 s before the
 * fire command, the burn, 1 s after), analyses it with drift correction
 * and the given compensation (rig values when rig_fn > 0), exports 32
 * points, and compares with the motor file: every exported point
 * against the true curve at its time (the export's time plus the
 * reported thrust start, less the sim's ignition at 1.3 s).
 */
static int fire_and_check(const struct fire_case *fc, double fn_hz, double zeta, int comp,
			  double rig_fn, double rig_zeta, struct thrust_result *r,
			  struct fire_check *ck)
{
	char opts[1024];
	struct motor_curve m, ex;
	struct curve_stats ms;
	struct thrust_options o;
	struct curve_export_report rep;
	struct ad_error err = TEST_ERROR;
	double *t, *f, *c, pk = 0;
	size_t n;
	int rc;

	memset(ck, 0, sizeof(*ck));
	motor_curve_init(&m);
	CHECK_INT(motor_read_eng(test_fixture(fc->motor), 0, &m, NULL, NULL), 0);
	CHECK_INT(curve_stats_motor(&m, &ms, NULL), 0);
	pk = ms.peak_thrust_n;
	snprintf(opts, sizeof(opts), "motor=%s&fn_hz=%g&zeta=%g&igniter_delay_s=1.3&%s",
		 test_fixture(fc->motor), fn_hz, zeta, fc->cell);
	n = sim_stand_cell(opts, fc->n_per_v, 5000, m.t_s[m.n - 1] + 2.3, &t, &f);
	c = malloc(n * sizeof(double));
	thrust_options_default(&o);
	o.drift_correction = 1;
	o.compensation = comp;
	o.stand_fn_hz = rig_fn;
	o.stand_zeta = rig_zeta;
	rc = thrust_analyse(t, f, n, &o, r, c, &err);
	CHECK_MSG(rc == 0, "%s: %s", fc->motor, err.msg);
	if (rc == 0) {
		rc = thrust_export(t, c, n, r, 32, &ex, &rep, &err);
		CHECK_MSG(rc == 0, "%s: export: %s", fc->motor, err.msg);
	}
	if (rc == 0) {
		for (size_t k = 0; k < ex.n; k++) {
			double ta = ex.t_s[k] + r->thrust_start_s - 1.3;
			ck->worst_point = fmax(ck->worst_point,
					       fabs(ex.f_n[k] - motor_thrust_at(&m, ta)) / pk);
		}
		ck->points = ex.n;
		ck->peak_err = r->peak_thrust_n / pk - 1;
		ck->raw_peak_err = r->peak_raw_n / pk - 1;
		ck->impulse_err = rep.impulse_error_rel;
		ck->burn_err = rep.burn_time_error_rel;
		ck->file_impulse_err = r->total_impulse_ns / ms.total_impulse_ns - 1;
		ck->file_burn_err = r->burn_time_s / ms.burn_time_s - 1;
		motor_curve_free(&ex);
	}
	motor_curve_free(&m);
	free(t);
	free(f);
	free(c);
	return rc;
}

/*
 * The case: a G80T on a 90 Hz, zeta 0.02 stand. Raw, the
 * reported peak is the ringing's overshoot, 6-8 % above the motor's
 * 107.0 N. With the rig's f_n and zeta: the peak within 2 % of the
 * motor's, every exported point within 3 % of the peak from the true
 * curve at its time, the export's impulse within 0.2 % of the reported
 * and its burn time within 1 %, and the reported impulse and burn time
 * those of the motor file (0.2 %, 1 %). The JSON's stand_compensation
 * numbers are in the result.
 */
TEST(g80t_on_lightly_damped_stand)
{
	struct thrust_result r;
	struct fire_check raw, ck;

	CHECK_INT(fire_and_check(&fires[0], 90, 0.02, THRUST_COMP_NONE, 0, 0, &r, &raw), 0);
	CHECK_STR(r.comp_source, "none");
	CHECK(isnan(r.comp_frequency_hz));
	CHECK_NEAR(r.peak_thrust_n, r.peak_raw_n, 0);
	CHECK_MSG(raw.peak_err > 0.05, "raw peak %+.2f %%", 100 * raw.peak_err);
	CHECK_INT(fire_and_check(&fires[0], 90, 0.02, THRUST_COMP_AUTO, 90, 0.02, &r, &ck), 0);
	CHECK_STR(r.comp_source, "rig");
	CHECK_INT(r.compensated, 1);
	CHECK_NEAR(r.comp_frequency_hz, 90, 0);
	CHECK_NEAR(r.comp_damping_ratio, 0.02, 0);
	CHECK_NEAR(r.comp_lowpass_hz, STAND_LOWPASS_REL * 90, 1e-9);
	CHECK_NEAR(r.peak_raw_n / 107.0 - 1, raw.peak_err, 1e-12);
	printf("  # G80T, 90 Hz, zeta 0.02: peak %+.2f %% (raw %+.2f %%), worst exported point "
	       "%.2f %% of the peak (raw %.2f %%), %zu points, export impulse %+.1e, burn %+.1e; "
	       "impulse %+.3f %% and burn %+.3f %% of the file's\n", 100 * ck.peak_err,
	       100 * ck.raw_peak_err, 100 * ck.worst_point, 100 * raw.worst_point, ck.points,
	       ck.impulse_err, ck.burn_err, 100 * ck.file_impulse_err, 100 * ck.file_burn_err);
	CHECK(fabs(ck.peak_err) <= 0.02);
	CHECK(ck.worst_point <= 0.03);
	CHECK(fabs(ck.impulse_err) <= 0.002);
	CHECK(fabs(ck.burn_err) <= 0.01);
	CHECK(fabs(ck.file_impulse_err) <= 0.002);
	CHECK(fabs(ck.file_burn_err) <= 0.01);
	CHECK(raw.worst_point > 0.1);
}

/*
 * The same from the fire alone (no rig values): the ringing detected
 * gives f_d, its decay zeta; source "detected", the same accuracy. A
 * rig whose stand is 10 % off the ringing in the record is used, and a
 * warning names both.
 */
TEST(g80t_compensated_from_detected_ringing)
{
	struct thrust_result r;
	struct fire_check ck;
	unsigned w0;

	CHECK_INT(fire_and_check(&fires[0], 90, 0.02, THRUST_COMP_AUTO, 0, 0, &r, &ck), 0);
	CHECK_STR(r.comp_source, "detected");
	CHECK_REL(r.comp_frequency_hz, 90, 0.01);
	CHECK_REL(r.comp_damping_ratio, 0.02, 0.15);
	CHECK_NEAR(r.ring_damping_ratio, r.comp_damping_ratio, 0);
	printf("  # detected: f_n %.3f Hz, zeta %.4f; peak %+.2f %%, worst point %.2f %%\n",
	       r.comp_frequency_hz, r.comp_damping_ratio, 100 * ck.peak_err, 100 * ck.worst_point);
	CHECK(fabs(ck.peak_err) <= 0.02);
	CHECK(ck.worst_point <= 0.03);
	CHECK(fabs(ck.impulse_err) <= 0.002);
	w0 = test_log()->warnings;
	CHECK_INT(fire_and_check(&fires[0], 90, 0.02, THRUST_COMP_AUTO, 99, 0.02, &r, &ck), 0);
	CHECK_STR(r.comp_source, "rig");
	CHECK(test_log()->warnings == w0 + 1);
}

/*
 * The certificates' curves of fixtures/motors (ThrustCurve's data for
 * the F32T, G80T, J125W, M1297W) fired on the 90 Hz, zeta 0.02 stand and
 * compensated with the rig's values: the reported total impulse and burn
 * time those of the file (0.2 %, 1 %), the peak within 2 %, every
 * exported point within 3 % of the peak.
 */
TEST(certificate_curves_through_stand)
{
	for (size_t q = 0; q < AD_ARRAY_SIZE(fires); q++) {
		struct thrust_result r;
		struct fire_check ck;
		if (fire_and_check(&fires[q], 90, 0.02, THRUST_COMP_AUTO, 90, 0.02, &r, &ck) != 0)
			continue;
		printf("  # %s: peak %+.2f %% (raw %+.2f %%), worst point %.2f %%, %zu points; "
		       "impulse %+.3f %%, burn %+.3f %% of the file's\n", fires[q].motor,
		       100 * ck.peak_err, 100 * ck.raw_peak_err, 100 * ck.worst_point, ck.points,
		       100 * ck.file_impulse_err, 100 * ck.file_burn_err);
		CHECK_MSG(fabs(ck.peak_err) <= 0.02, "%s", fires[q].motor);
		CHECK_MSG(ck.worst_point <= 0.03, "%s", fires[q].motor);
		CHECK_MSG(fabs(ck.impulse_err) <= 0.002, "%s", fires[q].motor);
		CHECK_MSG(fabs(ck.burn_err) <= 0.01, "%s", fires[q].motor);
		CHECK_MSG(fabs(ck.file_impulse_err) <= 0.002, "%s", fires[q].motor);
		CHECK_MSG(fabs(ck.file_burn_err) <= 0.01, "%s", fires[q].motor);
	}
}
