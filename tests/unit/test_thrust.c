/* Unit tests of analysis/thrust.c: synthetic curves with exact answers
 * (derived by hand in the comments), class boundaries, designation,
 * Isp, tare, drift, mass loss, ringing, filter, uncertainty (Monte
 * Carlo), and the real ThrustCurve fixtures analysed as curves. */
#include "tests/test.h"

#include <stdlib.h>

#include "common/format/motor.h"
#include "analysis/thrust.h"
#include "common/util.h"

/* Deterministic Gaussian noise (Box-Muller on a 64-bit LCG). */
static unsigned long long rng = 12345;
static double uni(void)
{
	rng = rng * 6364136223846793005ULL + 1442695040888963407ULL;
	return ((double)(rng >> 11) + 0.5) / 9007199254740992.0;
}
static double gauss(void)
{
	return sqrt(-2 * log(uni())) * cos(2 * AD_PI * uni());
}

/* Piecewise-linear curve through (bt[k], bf[k]), 0 outside, sampled at
 * t = i / rate for i = 0 .. n-1. */
static void sample_pwl(const double *bt, const double *bf, size_t nb, double rate,
		       size_t n, double *t, double *f)
{
	for (size_t i = 0; i < n; i++) {
		double x = (double)i / rate, v = 0;
		t[i] = x;
		for (size_t k = 1; k < nb; k++)
			if (x >= bt[k - 1] && x <= bt[k]) {
				v = bf[k - 1] + (bf[k] - bf[k - 1]) * (x - bt[k - 1]) / (bt[k] - bt[k - 1]);
				break;
			}
		f[i] = v;
	}
}

static struct thrust_result analyse(const double *t, const double *f, size_t n,
				    const struct thrust_options *o)
{
	struct thrust_result r;
	struct ad_error err = TEST_ERROR;
	int rc = thrust_analyse(t, f, n, o, &r, NULL, &err);
	CHECK_MSG(rc == 0, "thrust_analyse: %s", err.msg);
	return r;
}

/*
 * Rectangle, 1 kHz: 0 up to t = 1.000, 100 N from 1.001 to 2.000, 0 from
 * 2.001 (one-sample edges). Threshold 5 N: ignition on the rising edge at
 * 1.000 + 0.05 * 0.001 = 1.00005 s, burnout on the falling edge at
 * 2.000 + 0.95 * 0.001 = 2.00095 s, burn time 1.0009 s. Total impulse
 * (zero crossing 1.000 to 2.001): 0.05 + 100 * 0.999 + 0.05 = 100 N s.
 * Window: the edge parts 5..100 N over 0.00095 s are 52.5 * 0.00095 =
 * 0.049875 each: 99.9 + 2 * 0.049875 = 99.99975 N s. Average 99.99975 /
 * 1.0009 N. Class G (80, 160], percent (100 - 80) / 80 = 25 %.
 */
TEST(rectangle_exact)
{
	double bt[] = { 0, 1.0, 1.001, 2.0, 2.001, 3.0 }, bf[] = { 0, 0, 100, 100, 0, 0 };
	size_t n = 3001;
	double *t = malloc(n * sizeof(double)), *f = malloc(n * sizeof(double));
	struct thrust_options o;
	thrust_options_default(&o);
	sample_pwl(bt, bf, 6, 1000, n, t, f);
	struct thrust_result r = analyse(t, f, n, &o);
	CHECK_NEAR(r.ignition_time_s, 1.00005, 1e-9);
	CHECK_NEAR(r.burnout_time_s, 2.00095, 1e-9);
	CHECK_NEAR(r.burn_time_s, 1.0009, 1e-9);
	CHECK_NEAR(r.total_impulse_ns, 100.0, 1e-9);
	CHECK_NEAR(r.window_impulse_ns, 99.99975, 1e-9);
	CHECK_NEAR(r.average_thrust_n, 99.99975 / 1.0009, 1e-9);
	CHECK_NEAR(r.peak_thrust_n, 100, 0);
	CHECK_STR(r.impulse_class, "G");
	CHECK_NEAR(r.percent_of_class, 25.0, 1e-9);
	CHECK_STR(r.designation, "G100");
	CHECK_NEAR(r.tare_n, 0, 0);
	CHECK_INT(r.samples, 3001);
	CHECK_NEAR(r.rate_hz, 1000, 1e-6);
	CHECK(isnan(r.isp_s));
	CHECK(isnan(r.stand_frequency_hz));	/* no ringing in a clean curve */
	CHECK_INT(r.filtered, 0);
	free(t);
	free(f);
}

/*
 * Triangle, 1 kHz: 0 at 1.0 s, 200 N at 1.5 s, 0 at 2.5 s. Total impulse
 * 0.5 * 1.5 * 200 = 150 N s. Threshold 10 N: ignition 1.0 + 0.05 * 0.5 =
 * 1.025 s, burnout 2.5 - 0.05 * 1.0 = 2.45 s, burn time 1.425 s. Window
 * impulse: 150 minus the corner triangles 0.5 * 0.025 * 10 = 0.125 and
 * 0.5 * 0.05 * 10 = 0.25: 149.625 N s; average 149.625 / 1.425 = 105 N.
 * Class G, percent (150 - 80) / 80 = 87.5 %. With 0.1 kg of propellant:
 * Isp = 150 / (0.1 * 9.80665) = 152.9569... s.
 */
TEST(triangle_exact)
{
	double bt[] = { 0, 1.0, 1.5, 2.5, 3.5 }, bf[] = { 0, 0, 200, 0, 0 };
	size_t n = 3501;
	double *t = malloc(n * sizeof(double)), *f = malloc(n * sizeof(double));
	struct thrust_options o;
	thrust_options_default(&o);
	o.prop_mass_kg = 0.1;
	o.delay_s = 6;
	sample_pwl(bt, bf, 5, 1000, n, t, f);
	struct thrust_result r = analyse(t, f, n, &o);
	CHECK_NEAR(r.total_impulse_ns, 150, 1e-9);
	CHECK_NEAR(r.ignition_time_s, 1.025, 1e-9);
	CHECK_NEAR(r.burnout_time_s, 2.45, 1e-9);
	CHECK_NEAR(r.burn_time_s, 1.425, 1e-9);
	CHECK_NEAR(r.window_impulse_ns, 149.625, 1e-9);
	CHECK_NEAR(r.average_thrust_n, 105, 1e-9);
	CHECK_NEAR(r.peak_thrust_n, 200, 0);
	CHECK_NEAR(r.peak_time_s, 1.5, 1e-12);
	CHECK_NEAR(r.percent_of_class, 87.5, 1e-9);
	CHECK_STR(r.designation, "G105-6");
	CHECK_NEAR(r.isp_s, 150 / (0.1 * 9.80665), 1e-9);
	free(t);
	free(f);
}

/*
 * Trapezoid, 100 Hz: 0 at 0.2 s, 50 N at 0.4 s, 50 N to 1.4 s, 0 at
 * 1.8 s. Total 0.5*0.2*50 + 50*1.0 + 0.5*0.4*50 = 5 + 50 + 10 = 65 N s.
 * Threshold 2.5 N: ignition 0.2 + 0.05*0.2 = 0.21 s, burnout
 * 1.8 - 0.05*0.4 = 1.78 s, burn time 1.57 s. Window 65 - 0.5*0.01*2.5 -
 * 0.5*0.02*2.5 = 64.9625 N s; average 64.9625 / 1.57 N = 41.38 -> F41.
 * Class F (40, 80], percent (65 - 40) / 40 = 62.5 %. Plugged: F41-P.
 */
TEST(trapezoid_exact)
{
	double bt[] = { 0, 0.2, 0.4, 1.4, 1.8, 2.5 }, bf[] = { 0, 0, 50, 50, 0, 0 };
	size_t n = 251;
	double t[251], f[251];
	struct thrust_options o;
	thrust_options_default(&o);
	o.delay_s = THRUST_DELAY_PLUGGED;
	sample_pwl(bt, bf, 6, 100, n, t, f);
	struct thrust_result r = analyse(t, f, n, &o);
	CHECK_NEAR(r.total_impulse_ns, 65, 1e-9);
	CHECK_NEAR(r.ignition_time_s, 0.21, 1e-9);
	CHECK_NEAR(r.burnout_time_s, 1.78, 1e-9);
	CHECK_NEAR(r.burn_time_s, 1.57, 1e-9);
	CHECK_NEAR(r.window_impulse_ns, 64.9625, 1e-9);
	CHECK_NEAR(r.average_thrust_n, 64.9625 / 1.57, 1e-9);
	CHECK_STR(r.impulse_class, "F");
	CHECK_NEAR(r.percent_of_class, 62.5, 1e-9);
	CHECK_STR(r.designation, "F41-P");
}

/* The class boundaries of the issue, (lower, upper] and the ceil rule. */
TEST(class_boundaries)
{
	static const struct {
		double i;
		const char *cls;
	} cases[] = {
		{ 0.01, "1/8A" }, { 0.3125, "1/8A" }, { 0.3126, "1/4A" }, { 0.625, "1/4A" },
		{ 0.6251, "1/2A" }, { 1.25, "1/2A" }, { 1.26, "A" }, { 2.50, "A" },
		{ 2.51, "B" }, { 5.0, "B" }, { 10.0, "C" }, { 20.0, "D" }, { 40.0, "E" },
		{ 80.0, "F" }, { 160.0, "G" }, { 160.01, "H" }, { 320, "H" }, { 640, "I" },
		{ 640.5, "J" }, { 1280, "J" }, { 2560, "K" }, { 5120, "L" }, { 10240, "M" },
		{ 20480, "N" }, { 40960, "O" }, { 40960.1, "P" }, { 81920, "P" }, { 81921, "Q" },
	};
	for (size_t i = 0; i < AD_ARRAY_SIZE(cases); i++) {
		char buf[8];
		CHECK_INT(thrust_impulse_class(cases[i].i, buf, sizeof(buf), NULL, NULL), 0);
		CHECK_MSG(strcmp(buf, cases[i].cls) == 0, "%g N s -> %s, want %s", cases[i].i,
			  buf, cases[i].cls);
	}
	{
		char buf[8];
		double lo, hi;
		CHECK_INT(thrust_impulse_class(100, buf, sizeof(buf), &lo, &hi), 0);
		CHECK_NEAR(lo, 80, 0);
		CHECK_NEAR(hi, 160, 0);
		CHECK_INT(thrust_impulse_class(0.2, buf, sizeof(buf), &lo, &hi), 0);
		CHECK_NEAR(lo, 0, 0);
		CHECK_NEAR(hi, 0.3125, 0);
		CHECK_INT(thrust_impulse_class(0, buf, sizeof(buf), NULL, NULL), AD_ERR_RANGE);
		CHECK_INT(thrust_impulse_class(-5, buf, sizeof(buf), NULL, NULL), AD_ERR_RANGE);
	}
}

/* Designation: letter + average rounded half away from zero + delay. */
TEST(designation_rounding)
{
	char b[32];
	thrust_designation("I", 64.5, 15, b, sizeof(b));
	CHECK_STR(b, "I65-15");
	thrust_designation("I", 64.49, 15, b, sizeof(b));
	CHECK_STR(b, "I64-15");
	thrust_designation("J", 139.6, THRUST_DELAY_PLUGGED, b, sizeof(b));
	CHECK_STR(b, "J140-P");
	thrust_designation("G", 40.2, THRUST_DELAY_UNKNOWN, b, sizeof(b));
	CHECK_STR(b, "G40");
	thrust_designation("C", 6.0, 0, b, sizeof(b));
	CHECK_STR(b, "C6-0");
	thrust_designation("1/2A", 6.4, 2.5, b, sizeof(b));
	CHECK_STR(b, "1/2A6-3");
}

/* A curve with an offset, noise and a spike in the pre-ignition window:
 * the MAD-trimmed tare is the offset within its uncertainty; a plain mean
 * would be off by 30 N / 900 = 0.033 N, 20 times the tolerance. */
TEST(tare_robust_to_spike)
{
	double bt[] = { 0, 1.0, 1.1, 2.0, 2.1, 3.0 }, bf[] = { 0, 0, 100, 100, 0, 0 };
	size_t n = 3001;
	double *t = malloc(n * sizeof(double)), *f = malloc(n * sizeof(double));
	struct thrust_options o;
	thrust_options_default(&o);
	sample_pwl(bt, bf, 6, 1000, n, t, f);
	rng = 7;
	for (size_t i = 0; i < n; i++)
		f[i] += 5.0 + 0.05 * gauss();
	f[400] += 30;
	struct thrust_result r = analyse(t, f, n, &o);
	CHECK_NEAR(r.tare_n, 5.0, 4 * 0.05 / sqrt(900.0));
	CHECK(r.tare_outliers >= 1);
	CHECK_REL(r.noise_rms_n, 0.05, 0.1);
	/* total impulse: 0.5*0.1*100 * 2 + 100 * 0.9 = 100 N s */
	CHECK_NEAR(r.total_impulse_ns, 100, 0.05);
	free(t);
	free(f);
}

/* Drift 0.3 N/s and a 2 N offset on a 10 s record: the correction through
 * the pre and post windows recovers the slope and the impulse; without
 * it the impulse is off by about slope * t_mid * burn = 0.3*4*2 N s. */
TEST(drift_correction_recovers_slope)
{
	double bt[] = { 0, 3.0, 3.2, 4.8, 5.0, 10.0 }, bf[] = { 0, 0, 80, 80, 0, 0 };
	size_t n = 10001;
	double *t = malloc(n * sizeof(double)), *f = malloc(n * sizeof(double));
	struct thrust_options o;
	thrust_options_default(&o);
	sample_pwl(bt, bf, 6, 1000, n, t, f);
	rng = 99;
	for (size_t i = 0; i < n; i++)
		f[i] += 2.0 + 0.3 * t[i] + 0.02 * gauss();
	o.drift_correction = 1;
	struct thrust_result r = analyse(t, f, n, &o);
	CHECK_NEAR(r.drift_n_per_s, 0.3, 0.002);
	/* true impulse 0.5*0.2*80*2 + 80*1.6 = 144 N s */
	CHECK_REL(r.total_impulse_ns, 144, 0.001);
	o.drift_correction = 0;
	struct thrust_result r0 = analyse(t, f, n, &o);
	CHECK(fabs(r0.total_impulse_ns - 144) > 1.0);
	CHECK_NEAR(r0.drift_n_per_s, 0, 0);
	free(t);
	free(f);
}

/* A record too short after burnout for a drift window: an error. */
TEST(drift_needs_post_window)
{
	double bt[] = { 0, 1.0, 1.1, 2.0, 2.01 }, bf[] = { 0, 0, 50, 50, 0 };
	size_t n = 2011;
	double *t = malloc(n * sizeof(double)), *f = malloc(n * sizeof(double));
	struct thrust_options o;
	struct thrust_result r;
	struct ad_error err = TEST_ERROR;
	thrust_options_default(&o);
	o.drift_correction = 1;
	sample_pwl(bt, bf, 5, 1000, n, t, f);
	f[n - 1] = 50;	/* still burning at the end */
	CHECK_INT(thrust_analyse(t, f, n, &o, &r, NULL, &err), AD_ERR_RANGE);
	CHECK(strstr(err.msg, "post-burn") != NULL);
	free(t);
	free(f);
}

/*
 * Vertical stand: the cell reads the true thrust F(t) minus the weight of
 * the burnt propellant, m g0 phi(t), phi = delivered impulse fraction,
 * over a tare offset. With --mass-loss the true impulse comes back; the
 * uncorrected reading loses about m g0 * (mean 1 - phi) * burn time.
 */
TEST(mass_loss_recovers_true_thrust)
{
	double bt[] = { 0, 1.0, 1.05, 3.0, 3.2, 5.0 }, bf[] = { 0, 0, 60, 40, 0, 0 };
	size_t n = 5001;
	double *t = malloc(n * sizeof(double)), *f = malloc(n * sizeof(double));
	double *corr = malloc(n * sizeof(double)), tot, cum = 0, m = 0.5;
	struct thrust_options o;
	struct thrust_result r;
	struct ad_error err = TEST_ERROR;
	thrust_options_default(&o);
	sample_pwl(bt, bf, 6, 1000, n, t, f);
	tot = thrust_integrate(t, f, n, 0, 5.0);
	double *truth = malloc(n * sizeof(double));
	memcpy(truth, f, n * sizeof(double));
	for (size_t i = 0; i < n; i++) {
		if (i > 0)
			cum += 0.5 * (truth[i] + truth[i - 1]) * (t[i] - t[i - 1]);
		f[i] = 12.0 + truth[i] - m * AD_G0 * cum / tot;
	}
	o.mass_loss = 1;
	o.prop_mass_kg = m;
	CHECK_INT(thrust_analyse(t, f, n, &o, &r, corr, &err), 0);
	CHECK_REL(r.total_impulse_ns, tot, 1e-4);
	CHECK_NEAR(r.mass_loss_n, m * AD_G0, 1e-12);
	double maxerr = 0;
	for (size_t i = 0; i < n; i++)
		if (fabs(corr[i] - truth[i]) > maxerr)
			maxerr = fabs(corr[i] - truth[i]);
	CHECK_MSG(maxerr < 0.01, "corrected thrust off by %g N", maxerr);
	/* both corrections: the post level's weight loss is not taken for drift */
	o.drift_correction = 1;
	CHECK_INT(thrust_analyse(t, f, n, &o, &r, corr, &err), 0);
	CHECK_NEAR(r.drift_n_per_s, 0, 1e-6);
	CHECK_REL(r.total_impulse_ns, tot, 1e-4);
	o.mass_loss = 0;
	o.drift_correction = 0;
	CHECK_INT(thrust_analyse(t, f, n, &o, &r, corr, &err), 0);
	CHECK(r.total_impulse_ns < tot - 1.0);
	/* mass loss without a propellant mass is a usage error */
	o.mass_loss = 1;
	o.prop_mass_kg = 0;
	CHECK_INT(thrust_analyse(t, f, n, &o, &r, corr, &err), AD_ERR_ARG);
	free(t);
	free(f);
	free(corr);
	free(truth);
}

/* Ringing: a damped 87 Hz oscillation started by the ignition, over a
 * burn with noise and 50 Hz hum; found within 1 % (the hum is excluded
 * because it is as strong before ignition). Hum alone: no ringing. */
static void ringing_record(double *t, double *f, size_t n, double rate, int ring)
{
	double bt[] = { 0, 1.0, 1.02, 2.5, 2.7, 4.0 }, bf[] = { 0, 0, 120, 100, 0, 0 };
	sample_pwl(bt, bf, 6, rate, n, t, f);
	for (size_t i = 0; i < n; i++) {
		double x = t[i] - 1.0, wd = 2 * AD_PI * 87.0;
		if (ring && x > 0)
			f[i] += 15.0 * exp(-0.03 * wd * x) * sin(wd * x);
		f[i] += 1.0 * sin(2 * AD_PI * 50 * t[i] + 0.3) + 0.2 * gauss();
	}
}

TEST(ringing_frequency_within_1pct)
{
	size_t n = 20001;
	double rate = 5000;
	double *t = malloc(n * sizeof(double)), *f = malloc(n * sizeof(double));
	struct thrust_options o;
	thrust_options_default(&o);
	rng = 3;
	ringing_record(t, f, n, rate, 1);
	struct thrust_result r = analyse(t, f, n, &o);
	CHECK_MSG(isfinite(r.stand_frequency_hz), "no ringing found");
	CHECK_REL(r.stand_frequency_hz, 87.0 * sqrt(1 - 0.03 * 0.03), 0.01);
	CHECK_INT(r.filtered, 0);
	ringing_record(t, f, n, rate, 0);
	r = analyse(t, f, n, &o);
	CHECK_MSG(isnan(r.stand_frequency_hz), "hum reported as ringing at %g Hz",
		  r.stand_frequency_hz);
	free(t);
	free(f);
}

/* The filter only acts when asked for: without it the corrected curve is
 * exactly the record minus the tare; with a low-pass the 87 Hz ringing
 * is gone and the impulse is unchanged. */
TEST(filter_only_with_option)
{
	size_t n = 20001;
	double rate = 5000;
	double *t = malloc(n * sizeof(double)), *f = malloc(n * sizeof(double));
	double *c = malloc(n * sizeof(double));
	struct thrust_options o;
	struct thrust_result r, rf;
	thrust_options_default(&o);
	rng = 5;
	ringing_record(t, f, n, rate, 1);
	CHECK_INT(thrust_analyse(t, f, n, &o, &r, c, NULL), 0);
	CHECK_INT(r.filtered, 0);
	for (size_t i = 0; i < n; i++)
		if (c[i] != f[i] - r.tare_n) {
			CHECK_MSG(0, "sample %zu changed without a filter", i);
			break;
		}
	o.filter_kind = THRUST_FILTER_LOWPASS;
	o.filter_hz = 30;
	CHECK_INT(thrust_analyse(t, f, n, &o, &rf, c, NULL), 0);
	CHECK_INT(rf.filtered, 1);
	CHECK(rf.peak_thrust_n < r.peak_thrust_n - 5);	/* the ringing overshoot is gone */
	CHECK_REL(rf.total_impulse_ns, r.total_impulse_ns, 0.003);
	o.filter_kind = THRUST_FILTER_NOTCH;
	o.filter_hz = 50;
	CHECK_INT(thrust_analyse(t, f, n, &o, &rf, c, NULL), 0);
	CHECK_INT(rf.filtered, 1);
	free(t);
	free(f);
	free(c);
}

/*
 * Uncertainty: on a noisy synthetic curve the spread of the total impulse
 * over 300 noise realisations matches the reported standard uncertainty
 * (closed form sqrt((sigma dt)^2 N + (T sigma / sqrt(N_tare))^2)) within
 * the sampling error of a 300-sample standard deviation (~4 %, allow 15 %).
 */
TEST(uncertainty_monte_carlo)
{
	double bt[] = { 0, 1.0, 1.05, 2.0, 2.1, 3.0 }, bf[] = { 0, 0, 50, 40, 0, 0 };
	size_t n = 3001, trials = 300;
	double *t = malloc(n * sizeof(double)), *f0 = malloc(n * sizeof(double));
	double *f = malloc(n * sizeof(double)), sum = 0, sum2 = 0, usum = 0;
	double sigma = 0.4, truth;
	struct thrust_options o;
	thrust_options_default(&o);
	sample_pwl(bt, bf, 6, 1000, n, t, f0);
	truth = thrust_integrate(t, f0, n, 0, 3);
	rng = 2024;
	for (size_t k = 0; k < trials; k++) {
		for (size_t i = 0; i < n; i++)
			f[i] = f0[i] + sigma * gauss();
		struct thrust_result r = analyse(t, f, n, &o);
		sum += r.total_impulse_ns;
		sum2 += r.total_impulse_ns * r.total_impulse_ns;
		usum += r.impulse_uncertainty_ns;
		if (k == 0) {
			/* the closed form from the reported parts */
			double T = r.thrust_end_s - r.thrust_start_s;
			double want = hypot(r.noise_rms_n * 0.001 * sqrt((double)r.window_samples),
					    T * r.noise_rms_n / sqrt((double)r.tare_samples));
			CHECK_REL(r.impulse_uncertainty_ns, want, 1e-9);
		}
	}
	double mean = sum / (double)trials;
	double sd = sqrt((sum2 - sum * sum / (double)trials) / (double)(trials - 1));
	double u = usum / (double)trials;
	CHECK_REL(sd, u, 0.15);
	CHECK_NEAR(mean, truth, 4 * sd / sqrt((double)trials) + 0.01);
	/* calibration part: 1 % of the impulse adds in quadrature */
	o.cal_rel_uncertainty = 0.01;
	struct thrust_result rc = analyse(t, f0, n, &o);
	CHECK_NEAR(rc.impulse_uncertainty_ns, 0.01 * truth, 1e-9);
	free(t);
	free(f0);
	free(f);
}

/* The real ThrustCurve curves analysed as curves (with the implied (0,0)):
 * the total impulse is the file's own impulse exactly, the class is the
 * designation's letter, and the certified total impulse and average
 * thrust are met within the certification tolerances (6.7 % impulse,
 * 20 % average thrust; reference/static-test.md). Two known departures
 * of the data files from their certificates: the I65W file integrates to
 * 659.9 N s, above the I limit of 640 (class J from this curve); the
 * K550W certificate's 396.8 N average is 1539 N s / 3.879 s, a burn time
 * longer than the 5 % rule gives on this curve (3.02 s), so its average
 * is checked against the designation's 550 N instead. */
TEST(real_curves_analysed)
{
	static const char *const files[] = {
		"AeroTech_F32T.eng", "AeroTech_G80T.eng", "AeroTech_I65W.eng",
		"AeroTech_J125W.eng", "AeroTech_K550W.eng", "AeroTech_M1297W.eng",
	};
	for (size_t i = 0; i < AD_ARRAY_SIZE(files); i++) {
		char rel[128];
		struct motor_curve m;
		struct thrust_options o;
		snprintf(rel, sizeof(rel), "motors/%s", files[i]);
		CHECK_INT(motor_read_eng(test_fixture(rel), 0, &m, NULL, NULL), 0);
		double *t = malloc((m.n + 1) * sizeof(double)), *f = malloc((m.n + 1) * sizeof(double));
		t[0] = f[0] = 0;
		memcpy(t + 1, m.t_s, m.n * sizeof(double));
		memcpy(f + 1, m.f_n, m.n * sizeof(double));
		thrust_options_default(&o);
		o.prop_mass_kg = m.prop_mass_kg;
		struct thrust_result r = analyse(t, f, m.n + 1, &o);
		CHECK_NEAR(r.total_impulse_ns, motor_total_impulse(&m), 1e-9);
		int i65 = strstr(rel, "I65W") != NULL, k550 = strstr(rel, "K550W") != NULL;
		CHECK_MSG(r.impulse_class[0] == (i65 ? 'J' : m.name[0]), "%s: class %s", rel,
			  r.impulse_class);
		const char *p = strstr(m.comment, "total impulse ");
		double cert = strtod(p + 14, NULL);
		p = strstr(m.comment, "average thrust ");
		double cert_avg = strtod(p + 15, NULL);
		CHECK_REL(r.total_impulse_ns, cert, 0.067);
		if (!k550)
			CHECK_REL(r.average_thrust_n, cert_avg, 0.20);
		/* the designation's number is the average thrust (F32, G80 ...) */
		CHECK_REL(r.average_thrust_n, strtod(m.name + 1, NULL), k550 ? 0.05 : 0.20);
		CHECK_NEAR(r.isp_s, r.total_impulse_ns / (m.prop_mass_kg * AD_G0), 1e-9);
		printf("  # %s: I %.2f N s (cert %.1f), burn %.3f s, avg %.2f N (cert %.2f), %s, Isp %.1f s\n",
		       files[i], r.total_impulse_ns, cert, r.burn_time_s, r.average_thrust_n,
		       cert_avg, r.designation, r.isp_s);
		motor_curve_free(&m);
		free(t);
		free(f);
	}
}

TEST(bad_input_rejected)
{
	double t[] = { 0, 1, 1, 2 }, f[] = { 0, 1, 2, 0 };
	struct thrust_options o;
	struct thrust_result r;
	struct ad_error err = TEST_ERROR;
	thrust_options_default(&o);
	CHECK_INT(thrust_analyse(t, f, 4, &o, &r, NULL, &err), AD_ERR_FORMAT);
	CHECK(strstr(err.msg, "sample 3") != NULL);
	CHECK_INT(thrust_analyse(t, f, 2, &o, &r, NULL, &err), AD_ERR_RANGE);
	double t2[] = { 0, 1, 2, 3 }, z[] = { 0, 0, 0, 0 };
	CHECK_INT(thrust_analyse(t2, z, 4, &o, &r, NULL, &err), AD_ERR_NUMERIC);
	double nanf[] = { 0, NAN, 1, 0 };
	CHECK_INT(thrust_analyse(t2, nanf, 4, &o, &r, NULL, &err), AD_ERR_FORMAT);
}

/* A reversed cell: the burn reads as a dip; the error says so. */
TEST(reversed_cell_detected)
{
	double bt[] = { 0, 1.0, 1.1, 2.0, 2.1, 3.0 }, bf[] = { 0, 0, -100, -100, 0, 0 };
	size_t n = 3001;
	double *t = malloc(n * sizeof(double)), *f = malloc(n * sizeof(double));
	struct thrust_options o;
	struct thrust_result r;
	struct ad_error err = TEST_ERROR;
	thrust_options_default(&o);
	sample_pwl(bt, bf, 6, 1000, n, t, f);
	rng = 11;
	for (size_t i = 0; i < n; i++)
		f[i] += 0.05 * gauss();
	CHECK_INT(thrust_analyse(t, f, n, &o, &r, NULL, &err), AD_ERR_NUMERIC);
	CHECK(strstr(err.msg, "reversed") != NULL);
	free(t);
	free(f);
}

/* thrust_integrate clips exactly to [a, b] inside segments. */
TEST(integrate_partial_segments)
{
	double t[] = { 0, 1, 2 }, f[] = { 0, 10, 10 };
	/* from 0.5 (f = 5) to 1.5: 0.5 * (5 + 10) * 0.5 + 10 * 0.5 = 8.75 */
	CHECK_NEAR(thrust_integrate(t, f, 3, 0.5, 1.5), 8.75, 1e-12);
	CHECK_NEAR(thrust_integrate(t, f, 3, -1, 5), 15, 1e-12);
	CHECK_NEAR(thrust_integrate(t, f, 3, 1.5, 0.5), 0, 0);
}

/* ---- the ringing detector on real curves through an exact stand ------ */

/* The .eng curve (with its implied (0, 0)) at time x, 0 outside. */
static double eng_at(const struct motor_curve *m, double x)
{
	double tp = 0, fp = 0;
	if (x <= 0)
		return 0;
	for (size_t k = 0; k < m->n; k++) {
		if (x <= m->t_s[k])
			return fp + (m->f_n[k] - fp) * (x - tp) / (m->t_s[k] - tp);
		tp = m->t_s[k];
		fp = m->f_n[k];
	}
	return 0;
}

/*
 * Record of a stand x'' + 2 zeta wn x' + wn^2 x = wn^2 u (fn_hz = 0: no
 * stand, x = u) driven by the motor curve u ignited at t = 1 s, sampled
 * at rate, plus Gaussian noise of rms noise_n and hum of amplitude hum_n
 * at 50 Hz. The response is exact for u linear between samples: in
 * e = x - u, v = x' the particular solution for a constant slope s is
 * e = -2 zeta s / wn, v = s, and the deviation from it is the free
 * damped oscillation, e(h) = exp(-a h) (e0 cos wd h + (v0 + a e0) / wd
 * sin wd h), v(h) = exp(-a h) (v0 cos wd h - (wn^2 e0 + a v0) / wd
 * sin wd h), a = zeta wn, wd = wn sqrt(1 - zeta^2) (Meirovitch,
 * Fundamentals of Vibrations, sec. 2.4). Returns the number of samples.
 */
static size_t stand_record(const struct motor_curve *m, double rate, double fn_hz,
			   double zeta, double noise_n, double hum_n, double **tp,
			   double **fp)
{
	double burn = m->t_s[m->n - 1];
	size_t n = (size_t)((burn + 2.5) * rate);
	double *t = malloc(n * sizeof(double)), *f = malloc(n * sizeof(double));
	double wn = 2 * AD_PI * fn_hz, a = zeta * wn, wd = wn * sqrt(1 - zeta * zeta);
	double h = 1 / rate, e = 0, v = 0, ca = cos(wd * h), sa = sin(wd * h), ea = exp(-a * h);

	for (size_t i = 0; i < n; i++) {
		double u = eng_at(m, (double)i * h - 1.0);
		t[i] = (double)i * h;
		f[i] = fn_hz > 0 ? u + e : u;
		if (fn_hz > 0 && i + 1 < n) {
			double s = (eng_at(m, (double)(i + 1) * h - 1.0) - u) / h;
			double ep = -2 * zeta * s / wn, d0 = e - ep, d1 = v - s;
			double ne = ea * (d0 * ca + (d1 + a * d0) / wd * sa);
			double nv = ea * (d1 * ca - (wn * wn * d0 + a * d1) / wd * sa);
			e = ne + ep;
			v = nv + s;
		}
	}
	for (size_t i = 0; i < n; i++)
		f[i] += noise_n * gauss() + hum_n * sin(2 * AD_PI * 50 * t[i] + 0.7);
	*tp = t;
	*fp = f;
	return n;
}

static double ring_of(const struct motor_curve *m, double rate, double fn_hz, double zeta,
		      double noise_rel, double hum_rel)
{
	double *t, *f, pk = 0;
	for (size_t k = 0; k < m->n; k++)
		pk = fmax(pk, m->f_n[k]);
	size_t n = stand_record(m, rate, fn_hz, zeta, noise_rel * pk, hum_rel * pk, &t, &f);
	struct thrust_options o;
	thrust_options_default(&o);
	struct thrust_result r = analyse(t, f, n, &o);
	free(t);
	free(f);
	return r.stand_frequency_hz;
}

/*
 * Four real curves through stands of 30 .. 1500 Hz, zeta 0.01 .. 0.05, at
 * 5 and 10 kHz, with noise of 0.1 % and hum of 0.2 % of the peak thrust
 * (the 50 kgf rig's 0.1 N and 0.2 N on a G80T). The detector must never
 * report a wrong frequency: every result is null or the damped frequency
 * fn sqrt(1 - zeta^2) within 1 %. Where the curve excites the stand well
 * (marked 1 in want[]: measured, see docs/analysis.md) it must find it.
 * The stiff stands (400 .. 1000 Hz) are where the old largest-peak search
 * reported the 17-18 Hz that the moving median leaves of the curve.
 * Known misses (want 0, reported null): too little excitation above the
 * noise (the F32T's and K550W's softer ignitions at 400 .. 1500 Hz, the
 * M1297W's 100 ms ramp; the F32T at 120 Hz, zeta 0.05, where the peak
 * merges with the curve's own ripple). Known error: K550W 30 Hz zeta 0.01
 * reads 30.34 Hz (+1.1 %), checked to 2 % and stated in docs/analysis.md.
 */
TEST(ringing_real_curves_through_stand)
{
	static const char *const motors[] = {
		"AeroTech_G80T.eng", "AeroTech_F32T.eng", "AeroTech_K550W.eng",
		"AeroTech_M1297W.eng",
	};
	static const struct { double fn, zeta, rate; } cases[] = {
		{ 30, 0.01, 5000 }, { 60, 0.03, 5000 }, { 120, 0.05, 5000 },
		{ 250, 0.02, 10000 }, { 400, 0.02, 5000 }, { 700, 0.01, 10000 },
		{ 1000, 0.02, 5000 }, { 1000, 0.01, 10000 }, { 1500, 0.01, 10000 },
	};
	static const int want[4][9] = {
		{ 1, 1, 1, 1, 1, 1, 1, 1, 1 },	/* G80T */
		{ 1, 1, 0, 1, 0, 0, 0, 1, 0 },	/* F32T */
		{ 1, 1, 1, 1, 1, 1, 0, 1, 0 },	/* K550W */
		{ 0, 0, 0, 0, 0, 0, 0, 0, 0 },	/* M1297W */
	};
	int found = 0;
	rng = 11;
	for (size_t i = 0; i < AD_ARRAY_SIZE(motors); i++) {
		char rel[128];
		struct motor_curve m;
		snprintf(rel, sizeof(rel), "motors/%s", motors[i]);
		CHECK_INT(motor_read_eng(test_fixture(rel), 0, &m, NULL, NULL), 0);
		for (size_t c = 0; c < AD_ARRAY_SIZE(cases); c++) {
			double fd = cases[c].fn * sqrt(1 - cases[c].zeta * cases[c].zeta);
			double got = ring_of(&m, cases[c].rate, cases[c].fn, cases[c].zeta, 1e-3, 2e-3);
			double tol = 0.01;
			if (i == 2 && c == 0)
				tol = 0.02;	/* known error, see above */
			printf("  # %s fn %g zeta %g rate %g: %g Hz (damped %g)\n", motors[i],
			       cases[c].fn, cases[c].zeta, cases[c].rate, got, fd);
			CHECK_MSG(isnan(got) || fabs(got - fd) <= tol * fd,
				  "%s: fn %g Hz zeta %g at %g Hz: got %g Hz, want %g Hz or none",
				  motors[i], cases[c].fn, cases[c].zeta, cases[c].rate, got, fd);
			if (want[i][c])
				CHECK_MSG(isfinite(got), "%s: fn %g Hz zeta %g at %g Hz not found",
					  motors[i], cases[c].fn, cases[c].zeta, cases[c].rate);
			found += isfinite(got);
		}
		motor_curve_free(&m);
	}
	CHECK_INT(found, 20);
}

/* Without a stand resonance nothing is reported: the curve alone
 * (noise-free), with hum only, with noise only, and with both, at 5 and
 * 10 kHz. What the median leaves of the curve's shape is broadband. */
TEST(ringing_null_without_resonance)
{
	static const char *const motors[] = {
		"AeroTech_G80T.eng", "AeroTech_F32T.eng", "AeroTech_K550W.eng",
		"AeroTech_M1297W.eng",
	};
	static const double mix[][2] = { { 0, 0 }, { 0, 2e-3 }, { 1e-3, 0 }, { 1e-3, 2e-3 } };
	rng = 17;
	for (size_t i = 0; i < AD_ARRAY_SIZE(motors); i++) {
		char rel[128];
		struct motor_curve m;
		snprintf(rel, sizeof(rel), "motors/%s", motors[i]);
		CHECK_INT(motor_read_eng(test_fixture(rel), 0, &m, NULL, NULL), 0);
		for (size_t k = 0; k < AD_ARRAY_SIZE(mix); k++)
			for (double rate = 5000; rate <= 10000; rate += 5000) {
				double got = ring_of(&m, rate, 0, 0, mix[k][0], mix[k][1]);
				CHECK_MSG(isnan(got), "%s at %g Hz, noise %g hum %g: reported %g Hz",
					  motors[i], rate, mix[k][0], mix[k][1], got);
			}
		motor_curve_free(&m);
	}
}
