/*
 * Unit tests of the curve module (analysis/curve.h): the crossing rule
 * (plain on sparse records and motor files, the noise guard on dense
 * ones) with the Estes A8 against NFPA 1125 / ThrustCurve / OpenRocket,
 * "no burn found", cut-off records, and the export's rules (points on
 * the bends, not the noise; impulse, burn time, peak and class kept, a
 * refusal naming the points that keep them) on synthetic curves with
 * known answers and on the real ThrustCurve curves.
 */
#include "tests/test.h"

#include <stdlib.h>
#include <unistd.h>

#include <cjson/cJSON.h>

#include "analysis/curve.h"
#include "analysis/thrust.h"
#include "common/format/motor.h"
#include "common/log.h"
#include "common/util.h"

/* Deterministic Gaussian noise (Box-Muller on a 64-bit LCG). */
static unsigned long long rng = 4711;
static double uni(void)
{
	rng = rng * 6364136223846793005ULL + 1442695040888963407ULL;
	return ((double)(rng >> 11) + 0.5) / 9007199254740992.0;
}
static double gauss(void)
{
	return sqrt(-2 * log(uni())) * cos(2 * AD_PI * uni());
}

/* A motor file's points with the implied origin written out. */
static size_t with_origin(const struct motor_curve *m, double **t, double **f)
{
	*t = malloc((m->n + 1) * sizeof(double));
	*f = malloc((m->n + 1) * sizeof(double));
	(*t)[0] = (*f)[0] = 0;
	memcpy(*t + 1, m->t_s, m->n * sizeof(double));
	memcpy(*f + 1, m->f_n, m->n * sizeof(double));
	return m->n + 1;
}

/*
 * Estes A8 (ThrustCurve's data): peak 9.555 N at 0.246 s, threshold
 * 0.47775 N. Its first sample, 1.080 N at 0.016 s, is the igniter's
 * spike, followed by 0.293 N: the plain first crossing is on the segment
 * from (0, 0), at 0.016 x 0.47775 / 1.080 = 0.0070778 s; burnout on the
 * last segment, 0.532 + 0.002 x (4.146 - 0.47775) / 4.146 = 0.5337695 s:
 * burn time 0.52669 s (NFPA 1125, ThrustCurve and OpenRocket: 0.527 s).
 * Total impulse (trapezoids) 2.150398 N s: class A, window impulse
 * 2.148652 N s, average 4.0795 N: A4. The noise guard (three samples
 * above) would skip the spike and cross at 0.080 + 0.022 x (0.47775 -
 * 0.355) / (0.781 - 0.355) = 0.086338 s: 0.447 s, A5.
 */
TEST(estes_a8_sparse_rule)
{
	struct motor_curve m;
	struct curve_stats st;
	struct thrust_options o;
	struct thrust_result r;
	struct ad_error err = TEST_ERROR;
	double *t, *f, ign = 0.016 * 0.47775 / 1.080, bo = 0.532 + 0.002 * (4.146 - 0.47775) / 4.146;
	size_t n;

	motor_curve_init(&m);
	CHECK_INT(motor_read_eng(test_fixture("motors/Estes_A8.eng"), 0, &m, NULL, &err), 0);
	CHECK_INT(curve_stats_motor(&m, &st, &err), 0);
	CHECK_NEAR(st.w.ignition_s, ign, 1e-12);
	CHECK_NEAR(st.w.burnout_s, bo, 1e-12);
	CHECK_NEAR(st.burn_time_s, 0.527, 0.0005);
	CHECK_NEAR(st.total_impulse_ns, 2.150398, 1e-9);
	CHECK_STR(st.impulse_class, "A");
	CHECK_NEAR(st.average_thrust_n, 2.1486522439610467 / (bo - ign), 1e-9);
	/* the same record through thrust_analyse: as a motor file, and by its
	 * rate alone (26 points in 0.534 s: about 50 per second) */
	n = with_origin(&m, &t, &f);
	for (int motor_file = 0; motor_file <= 1; motor_file++) {
		char des[32];
		thrust_options_default(&o);
		o.motor_file = motor_file;
		CHECK_INT(thrust_analyse(t, f, n, &o, &r, NULL, &err), 0);
		CHECK_INT(r.crossing_run, 1);
		CHECK_NEAR(r.burn_time_s, bo - ign, 1e-12);
		CHECK_STR(r.impulse_class, "A");
		curve_designation(r.impulse_class, r.average_thrust_n, CURVE_DELAY_UNKNOWN, des,
				  sizeof(des));
		CHECK_STR(des, "A4");
		CHECK(r.complete);
	}
	/* the guard, where it applies, gives the other answer */
	CHECK_INT(curve_stats(t, f, n, CURVE_GUARD_RUN, &st, &err), 0);
	CHECK_NEAR(st.w.ignition_s, 0.080 + 0.022 * (0.47775 - 0.355) / (0.781 - 0.355), 1e-12);
	CHECK_NEAR(st.burn_time_s, 0.447, 0.0005);
	motor_curve_free(&m);
	free(t);
	free(f);
}

/* 10 samples per 100 ms is the boundary of the guard; a motor file never
 * gets it. */
TEST(guard_rule_by_rate)
{
	CHECK_INT(curve_guard_run(80, 0), 1);	/* an HX711 logger */
	CHECK_INT(curve_guard_run(99.9, 0), 1);
	CHECK_INT(curve_guard_run(100, 0), CURVE_GUARD_RUN);
	CHECK_INT(curve_guard_run(5000, 0), CURVE_GUARD_RUN);
	CHECK_INT(curve_guard_run(5000, 1), 1);
}

/*
 * A dense record (1 kHz) with a two-sample glitch of 20 N at 0.5 s in the
 * pre-ignition noise and a 100 N burn from 1.0 to 2.0 s (10 ms edges):
 * the guard ignores the glitch (ignition on the rising edge, 1.0 +
 * 0.01 x 5/100 = 1.0005 s); the plain rule would take the glitch.
 */
TEST(guard_ignores_glitch_in_dense_record)
{
	size_t n = 3001;
	double *t = malloc(n * sizeof(double)), *f = malloc(n * sizeof(double));
	struct curve_stats st;
	struct ad_error err = TEST_ERROR;

	for (size_t i = 0; i < n; i++) {
		double x = t[i] = (double)i / 1000;
		f[i] = x < 1.0 ? 0 : x < 1.01 ? 100 * (x - 1.0) / 0.01 : x < 2.0 ? 100
		       : x < 2.01 ? 100 * (2.01 - x) / 0.01 : 0;
	}
	f[500] = f[501] = 20;
	CHECK_INT(curve_stats(t, f, n, curve_guard_run(1000, 0), &st, &err), 0);
	CHECK_NEAR(st.w.ignition_s, 1.0005, 1e-9);
	CHECK_NEAR(st.w.burnout_s, 2.0095, 1e-9);
	CHECK_INT(curve_stats(t, f, n, 1, &st, &err), 0);
	CHECK(st.w.ignition_s < 0.6);
	free(t);
	free(f);
}

/* No burn: the message says so, with the peak seen and the threshold. */
TEST(no_burn_found)
{
	double t[] = { 0, 1, 2, 3 }, z[] = { 0, -0.1, 0, -0.2 }, spike[] = { 0, 0, 5, 0 };
	struct curve_stats st;
	struct thrust_options o;
	struct thrust_result r;
	struct ad_error err = TEST_ERROR;
	size_t n = 4000;
	double *tt = malloc(n * sizeof(double)), *ff = malloc(n * sizeof(double));

	CHECK_INT(curve_stats(t, z, 4, 1, &st, &err), AD_ERR_NUMERIC);
	CHECK(strstr(err.msg, "no burn found") != NULL);
	CHECK(strstr(err.msg, "0 N") != NULL);
	/* one sample above the threshold is no measurable time */
	CHECK_INT(curve_stats(t, spike, 4, 1, &st, &err), 0);
	/* a record of noise (0.1 N rms, 1 kHz): before, "total impulse
	 * -0.02 N s has no impulse class"; now no burn, with the peak and the
	 * threshold (10 x the noise) */
	rng = 99;
	for (size_t i = 0; i < n; i++) {
		tt[i] = (double)i / 1000;
		ff[i] = 0.1 * gauss();
	}
	thrust_options_default(&o);
	CHECK_INT(thrust_analyse(tt, ff, n, &o, &r, NULL, &err), AD_ERR_NUMERIC);
	CHECK_MSG(strstr(err.msg, "no burn found") != NULL && strstr(err.msg, "peaks at") &&
		  strstr(err.msg, "threshold"), "%s", err.msg);
	/* a burn of 0.5 N in that noise is one (20 noise deviations up) */
	for (size_t i = 1000; i < 3000; i++)
		ff[i] += 2.0;
	CHECK_MSG(thrust_analyse(tt, ff, n, &o, &r, NULL, &err) == 0, "%s", err.msg);
	CHECK_NEAR(r.total_impulse_ns, 4.0, 0.05);
	free(tt);
	free(ff);
}

/*
 * A record stopped while the motor burns: 1 kHz, 0 until 1 s, 100 N from
 * 1.01 s, the record ends at 2.2 s at 100 N (G80T-like fire cut by
 * --duration). Analysed, with a warning and complete = 0, the end_reason
 * naming the thrust at the end (100 % of the peak). A record starting
 * during the burn is flagged too.
 */
TEST(cut_off_record_flagged)
{
	size_t n = 2201;
	double *t = malloc(n * sizeof(double)), *f = malloc(n * sizeof(double));
	struct thrust_options o;
	struct thrust_result r;
	struct ad_error err = TEST_ERROR;
	unsigned w0;

	rng = 5;
	for (size_t i = 0; i < n; i++) {
		double x = t[i] = (double)i / 1000;
		f[i] = (x < 1.0 ? 0 : x < 1.01 ? 100 * (x - 1.0) / 0.01 : 100) + 0.05 * gauss();
	}
	thrust_options_default(&o);
	w0 = test_log()->warnings;
	CHECK_INT(thrust_analyse(t, f, n, &o, &r, NULL, &err), 0);
	CHECK_INT(r.complete, 0);
	CHECK_MSG(strstr(r.end_reason, "ends during the burn") != NULL, "%s", r.end_reason);
	CHECK(strstr(r.end_reason, "2.2000 s") != NULL);
	CHECK(test_log()->warnings == w0 + 1);
	/* a record that starts during the burn (a trimmed CSV): flagged */
	{
		struct curve_stats st;
		char why[256];
		CHECK_INT(curve_stats(t + 1500, f + 1500, n - 1500, 1, &st, &err), 0);
		CHECK_INT(curve_cut_off(t + 1500, f + 1500, n - 1500, &st, why, sizeof(why)), 1);
		CHECK_MSG(strstr(why, "starts during the burn") && strstr(why, "1.5000 s") &&
			  strstr(why, "ends during the burn"), "%s", why);
	}
	/* complete: the same burn ending at 2 s, with a second of tail */
	for (size_t i = 0; i < n; i++)
		f[i] = t[i] >= 2.0 && t[i] < 2.01 ? 100 * (2.01 - t[i]) / 0.01 : t[i] >= 2.01 ? 0 : f[i];
	CHECK_INT(thrust_analyse(t, f, n, &o, &r, NULL, &err), 0);
	CHECK_INT(r.complete, 1);
	CHECK_STR(r.end_reason, "");
	free(t);
	free(f);
}

/* ---- the export ------------------------------------------------------ */

/* Corners (0, 0) (0.02, 60) (0.10, 100) (0.13, 70) (1.20, 50) (1.25, 0)
 * s/N, offset by 0.5 s in a 5 kHz record. The peak is a sharp corner
 * (+500 and -1000 N/s), so that the largest noisy sample is within a
 * sample or two of it. */
#define TRAP_N 6
static const double trap_t[TRAP_N] = { 0, 0.02, 0.10, 0.13, 1.20, 1.25 };
static const double trap_f[TRAP_N] = { 0, 60, 100, 70, 50, 0 };

static double trap_at(double x)
{
	for (size_t k = 1; k < TRAP_N; k++)
		if (x >= trap_t[k - 1] && x <= trap_t[k])
			return trap_f[k - 1] + (trap_f[k] - trap_f[k - 1]) * (x - trap_t[k - 1]) /
						       (trap_t[k] - trap_t[k - 1]);
	return 0;
}

static size_t trap_record(double noise, double **t, double **f)
{
	size_t n = 10000;

	*t = malloc(n * sizeof(double));
	*f = malloc(n * sizeof(double));
	for (size_t i = 0; i < n; i++) {
		(*t)[i] = (double)i / 5000;
		(*f)[i] = trap_at((*t)[i] - 0.5) + noise * gauss();
	}
	return n;
}

/*
 * Points where the curve bends, not on the noise: the noisy polygon
 * (0.3 N rms, ten noise sequences) is exported with its four corners
 * and the closing zero, although 32 points are allowed, and at most two
 * more: where the noise placed a pinned point (the origin at the last
 * zero crossing, the peak at the largest noisy sample, the end at the
 * first zero crossing) a little beside its corner, the corner itself
 * is a bend of the measured curve. Every point lies within 1 ms of a
 * corner, none on a straight stretch; every value within 0.5 N of the
 * curve there (the least-squares fit averages the noise over the
 * neighbouring segments) but the peak, pinned to the reported peak; the
 * impulse is the reported total (to the 1 mN rounding), the burn time
 * within 1 %.
 */
TEST(export_points_on_bends_not_noise)
{
	for (unsigned seed = 1; seed <= 10; seed++) {
		double *t, *f;
		size_t n, corners = 0;
		struct curve_stats st;
		struct curve_export_opts eo = { 0 };
		struct curve_export_report rep;
		struct motor_curve ex;
		struct ad_error err = TEST_ERROR;

		rng = 2024 + seed;
		n = trap_record(0.3, &t, &f);
		CHECK_INT(curve_stats(t, f, n, CURVE_GUARD_RUN, &st, &err), 0);
		eo.noise_rms_n = 0.3;
		CHECK_MSG(curve_export(t, f, n, &st, &eo, &ex, &rep, &err) == 0, "%s", err.msg);
		CHECK_MSG(ex.n >= TRAP_N - 1 && ex.n <= TRAP_N + 1, "seed %u: %zu points", seed,
			  ex.n);
		for (size_t k = 0; k < ex.n; k++) {
			double ta = ex.t_s[k] + st.thrust_start_s - 0.5, near = 1;
			for (size_t c = 0; c < TRAP_N; c++)
				near = fmin(near, fabs(ta - trap_t[c]));
			/* the peak is where the largest noisy sample is: within
			 * 2 ms of the sharp corner (+500 N/s before it) */
			CHECK_MSG(near <= (fabs(ex.f_n[k] - st.peak_thrust_n) <= 0.0005 ? 2e-3 : 1e-3),
				  "seed %u: point %zu at %.5f s, %.2f ms from a corner", seed, k, ta,
				  1e3 * near);
			for (size_t c = 1; c < TRAP_N; c++)
				corners += fabs(ta - trap_t[c]) <= 1e-3;
			if (fabs(ex.f_n[k] - st.peak_thrust_n) > 0.0005 && k + 1 < ex.n)
				CHECK_MSG(fabs(ex.f_n[k] - trap_at(ta)) <= 0.5,
					  "seed %u: point %zu: %.3f N, the curve %.3f N", seed, k,
					  ex.f_n[k], trap_at(ta));
		}
		CHECK_MSG(corners >= TRAP_N - 1, "seed %u: %zu corners", seed, corners);
		CHECK_NEAR(ex.f_n[ex.n - 1], 0, 0);
		CHECK_REL(rep.st.total_impulse_ns, st.total_impulse_ns, 1e-5);
		CHECK(fabs(rep.burn_time_error_rel) <= CURVE_EXPORT_BURN_REL);
		CHECK_NEAR(rep.st.peak_thrust_n, st.peak_thrust_n, 0.0005);
		CHECK_STR(rep.st.impulse_class, st.impulse_class);
		motor_curve_free(&ex);
		/* without the noise figure, the noise gets the spare points */
		if (seed == 1) {
			eo.noise_rms_n = 0;
			CHECK_INT(curve_export(t, f, n, &st, &eo, &ex, &rep, &err), 0);
			CHECK_INT(ex.n, 32);
			motor_curve_free(&ex);
		}
		free(t);
		free(f);
	}
}

/*
 * A refusal names the rule and the number of points that keeps it: a
 * spike of 10 N at 10 ms falling to 1 N at 20 ms, then 1 N to 2.2 s,
 * zero at 2.3 s (threshold 0.5 N: the burn is the whole 2.2 s). Three
 * points (peak, one bend, the end) cannot hold both the impulse and the
 * burn time: the one free value is set by the impulse, and the burnout
 * crossing falls on the long last segment, far before 2.2 s. Four
 * points (the plateau's end) keep every rule.
 */
TEST(export_refusal_names_points)
{
	double bt[] = { 0, 0.01, 0.02, 2.2, 2.3 }, bf[] = { 0, 10, 1, 1, 0 };
	size_t n = 2501;
	double *t = malloc(n * sizeof(double)), *f = malloc(n * sizeof(double));
	struct curve_stats st;
	struct curve_export_opts eo = { .max_points = 3 };
	struct curve_export_report rep;
	struct motor_curve ex;
	struct ad_error err = TEST_ERROR;

	for (size_t i = 0; i < n; i++) {
		double x = t[i] = (double)i / 1000 + 0.0001, v = 0;
		for (size_t k = 1; k < 5; k++)
			if (x >= bt[k - 1] && x <= bt[k])
				v = bf[k - 1] + (bf[k] - bf[k - 1]) * (x - bt[k - 1]) / (bt[k] - bt[k - 1]);
		f[i] = v;
	}
	CHECK_INT(curve_stats(t, f, n, 1, &st, &err), 0);
	CHECK_INT(curve_export(t, f, n, &st, &eo, &ex, &rep, &err), AD_ERR_NUMERIC);
	CHECK_MSG(strstr(err.msg, "the 3-point export has a burn time") != NULL, "%s", err.msg);
	CHECK_MSG(strstr(err.msg, "4 points keep it") != NULL, "%s", err.msg);
	CHECK_INT(rep.points_needed, 4);
	CHECK(ex.n == 0 && ex.t_s == NULL);
	eo.max_points = 4;
	CHECK_INT(curve_export(t, f, n, &st, &eo, &ex, &rep, &err), 0);
	CHECK_INT(ex.n, 4);
	motor_curve_free(&ex);
	eo.max_points = 2;
	CHECK_INT(curve_export(t, f, n, &st, &eo, &ex, &rep, &err), AD_ERR_ARG);
	free(t);
	free(f);
}

/*
 * A reduction that would change the impulse class is refused: a
 * triangle of 5.0000002 N peak over 1 s holds 2.5000001 N s, class B
 * (A is (1.25, 2.5]). Its export, thrust rounded to 1 mN as a RASP file
 * holds it, peaks at 5.000 N: 2.5000 N s, class A. No other point helps
 * (the triangle has no other bend): the message says so.
 */
TEST(export_keeps_class)
{
	size_t n = 1001;
	double *t = malloc(n * sizeof(double)), *f = malloc(n * sizeof(double));
	double pk = 5.0000002;
	struct curve_stats st;
	struct curve_export_report rep;
	struct motor_curve ex;
	struct ad_error err = TEST_ERROR;

	for (size_t i = 0; i < n; i++) {
		t[i] = (double)i / 1000;
		f[i] = pk * (t[i] <= 0.5 ? t[i] / 0.5 : (1 - t[i]) / 0.5);
	}
	f[n - 1] = 0;
	CHECK_INT(curve_stats(t, f, n, 1, &st, &err), 0);
	CHECK_STR(st.impulse_class, "B");
	CHECK_INT(curve_export(t, f, n, &st, NULL, &ex, &rep, &err), AD_ERR_NUMERIC);
	CHECK_MSG(strstr(err.msg, "would change the impulse class") != NULL &&
		  strstr(err.msg, "is A") != NULL && strstr(err.msg, "is B") != NULL &&
		  strstr(err.msg, "no export of up to 2 points keeps it") != NULL, "%s", err.msg);
	CHECK_INT(rep.points_needed, 0);
	/* 1 mN more at the peak and the class is B at any rounding */
	for (size_t i = 0; i < n; i++)
		f[i] *= 5.001 / pk;
	CHECK_INT(curve_stats(t, f, n, 1, &st, &err), 0);
	CHECK_INT(curve_export(t, f, n, &st, NULL, &ex, &rep, &err), 0);
	CHECK_STR(rep.st.impulse_class, "B");
	motor_curve_free(&ex);
	free(t);
	free(f);
}

/*
 * The real curves (ThrustCurve's, fixtures/motors), resampled at 1 kHz
 * as a stand records them: the export of 32 points keeps the impulse
 * within 0.2 %, the burn time within 1 %, the peak and the class, and
 * writes and reads back as a RASP file with the same numbers (the
 * writer's rounding of times inside the tolerance).
 */
TEST(export_real_curves)
{
	static const char *const files[] = {
		"AeroTech_F32T.eng", "AeroTech_G80T.eng", "AeroTech_I65W.eng", "AeroTech_J125W.eng",
		"AeroTech_K550W.eng", "AeroTech_M1297W.eng", "Estes_A8.eng",
	};
	for (size_t i = 0; i < AD_ARRAY_SIZE(files); i++) {
		char rel[128];
		struct motor_curve m, ex, back;
		struct curve_stats st, sb;
		struct curve_export_report rep;
		struct ad_error err = TEST_ERROR;
		size_t n;
		double *t, *f;
		const char *out = test_tmp_path("export.eng");

		snprintf(rel, sizeof(rel), "motors/%s", files[i]);
		motor_curve_init(&m);
		CHECK_INT(motor_read_eng(test_fixture(rel), 0, &m, NULL, &err), 0);
		n = (size_t)(m.t_s[m.n - 1] * 1000) + 2;
		t = malloc(n * sizeof(double));
		f = malloc(n * sizeof(double));
		for (size_t k = 0; k < n; k++) {
			t[k] = (double)k / 1000;
			f[k] = motor_thrust_at(&m, t[k]);
		}
		CHECK_INT(curve_stats(t, f, n, 1, &st, &err), 0);
		CHECK_MSG(curve_export(t, f, n, &st, NULL, &ex, &rep, &err) == 0, "%s: %s", rel,
			  err.msg);
		CHECK(ex.n <= CURVE_EXPORT_POINTS);
		CHECK(fabs(rep.impulse_error_rel) <= CURVE_EXPORT_IMPULSE_REL);
		CHECK(fabs(rep.burn_time_error_rel) <= CURVE_EXPORT_BURN_REL);
		CHECK_NEAR(rep.st.peak_thrust_n, st.peak_thrust_n, 0.0005);
		CHECK_STR(rep.st.impulse_class, st.impulse_class);
		printf("  # %s: %zu points, impulse %+.2e, burn %+.2e, largest departure %.3f N "
		       "(%.2f %% of the peak)\n", files[i], ex.n, rep.impulse_error_rel,
		       rep.burn_time_error_rel, rep.max_deviation_n,
		       100 * rep.max_deviation_n / st.peak_thrust_n);
		memcpy(ex.name, m.name, sizeof(ex.name));
		memcpy(ex.manufacturer, m.manufacturer, sizeof(ex.manufacturer));
		memcpy(ex.delays, m.delays, sizeof(ex.delays));
		ex.diameter_mm = m.diameter_mm;
		ex.length_mm = m.length_mm;
		ex.prop_mass_kg = m.prop_mass_kg;
		ex.total_mass_kg = m.total_mass_kg;
		unlink(out);	/* the writer replaces no file (common/outfile.h) */
		CHECK_INT(motor_write_eng(out, &ex, &err), 0);
		motor_curve_init(&back);
		CHECK_INT(motor_read_eng(out, 0, &back, NULL, &err), 0);
		CHECK_INT(curve_stats_motor(&back, &sb, &err), 0);
		CHECK_REL(sb.total_impulse_ns, st.total_impulse_ns, CURVE_EXPORT_IMPULSE_REL);
		CHECK_REL(sb.burn_time_s, st.burn_time_s, CURVE_EXPORT_BURN_REL);
		CHECK_STR(sb.impulse_class, st.impulse_class);
		motor_curve_free(&back);
		motor_curve_free(&ex);
		motor_curve_free(&m);
		free(t);
		free(f);
	}
}

/* ---- every ThrustCurve sample curve ------------------------------- */

/* The window by the plain rule, written out separately: the first
 * sample above the threshold and the last, crossings interpolated. */
static void plain_window(const double *t, const double *f, size_t n, double *ign, double *bo)
{
	double pk = 0, thr;
	size_t i = 0, j = n - 1;

	for (size_t k = 0; k < n; k++)
		pk = f[k] > pk ? f[k] : pk;
	thr = CURVE_BURN_FRACTION * pk;
	while (!(f[i] > thr))
		i++;
	while (!(f[j] > thr))
		j--;
	*ign = i == 0 ? t[0] : t[i - 1] + (thr - f[i - 1]) / (f[i] - f[i - 1]) * (t[i] - t[i - 1]);
	*bo = j == n - 1 ? t[j] : t[j] + (f[j] - thr) / (f[j] - f[j + 1]) * (t[j + 1] - t[j]);
}

/* One sample curve of the JSON into t/f with the origin (0 if unusable:
 * times not increasing from 0, negative thrust, no final zero). */
static size_t tc_curve(const cJSON *samples, double *t, double *f, size_t cap)
{
	size_t n = 0;
	const cJSON *p;

	t[n] = f[n] = 0;
	n++;
	cJSON_ArrayForEach(p, samples) {
		double a, b;
		if (!cJSON_IsArray(p) || cJSON_GetArraySize(p) != 2 || n >= cap)
			return 0;
		a = cJSON_GetArrayItem(p, 0)->valuedouble;
		b = cJSON_GetArrayItem(p, 1)->valuedouble;
		if (a == 0 && b == 0 && n == 1)
			continue;	/* the origin, written out */
		if (!(a > t[n - 1]) || b < 0)
			return 0;
		t[n] = a;
		f[n++] = b;
	}
	return n >= 3 && f[n - 1] == 0 ? n : 0;
}

/*
 * Every sample curve of ThrustCurve's database (build/thrustcurve-db,
 * `make thrustcurve-db`): through the burn window as a motor file and as
 * a record through thrust_analyse, the window is the plain rule's
 * (written out above) to 1e-9, the total impulse the trapezoid's, and
 * thrust_analyse's numbers those of the curve module.
 */
TEST(thrustcurve_samples_burn_window)
{
	char path[1024];
	char *text;
	cJSON *root, *mo;
	size_t used = 0, skipped = 0;
	static double t[4096], f[4096];

	snprintf(path, sizeof(path), "%s/build/thrustcurve-db/package/thrustcurve-db.json",
		 getenv("AERODAQ_SRCDIR") ? getenv("AERODAQ_SRCDIR") : ".");
	text = test_read_file(path, NULL);
	if (!text) {
		test_skip("no %s (make thrustcurve-db)", path);
		return;
	}
	root = cJSON_Parse(text);
	free(text);
	CHECK(root != NULL);
	cJSON_ArrayForEach(mo, root) {
		const cJSON *s = cJSON_GetObjectItem(mo, "samples");
		struct motor_curve m;
		struct curve_stats st;
		struct thrust_options o;
		struct thrust_result r;
		struct ad_error err = TEST_ERROR;
		double ign, bo;
		size_t n = s ? tc_curve(s, t, f, 4096) : 0;
		if (!n) {
			skipped++;
			continue;
		}
		motor_curve_init(&m);
		m.n = n - 1;
		m.t_s = t + 1;
		m.f_n = f + 1;
		plain_window(t, f, n, &ign, &bo);
		if (!(bo > ign)) {
			skipped++;
			continue;
		}
		used++;
		CHECK_INT(curve_stats_motor(&m, &st, &err), 0);
		CHECK_NEAR(st.w.ignition_s, ign, 1e-9);
		CHECK_NEAR(st.w.burnout_s, bo, 1e-9);
		CHECK_NEAR(st.total_impulse_ns, motor_total_impulse(&m), 1e-9);
		thrust_options_default(&o);
		o.motor_file = 1;
		if (thrust_analyse(t, f, n, &o, &r, NULL, &err) == 0) {
			CHECK_NEAR(r.ignition_time_s, ign, 1e-9);
			CHECK_NEAR(r.burn_time_s, bo - ign, 1e-9);
			CHECK_NEAR(r.total_impulse_ns, st.total_impulse_ns, 1e-9 * st.total_impulse_ns);
			CHECK_STR(r.impulse_class, st.impulse_class);
		} else {
			CHECK_MSG(0, "%s: %s", cJSON_GetStringValue(cJSON_GetObjectItem(mo, "designation")),
				  err.msg);
		}
	}
	printf("  # %zu sample curves, %zu without usable samples\n", used, skipped);
	CHECK(used > 1000);
	cJSON_Delete(root);
}
