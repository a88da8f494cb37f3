/*
 * Unit tests of the numerical integration (predict_numeric): the closed
 * form reproduced with its own assumptions, the table of
 * reference/predictor.md (mass falling with impulse, density falling with
 * altitude), the rocket equation without drag, thrust-curve handling
 * (liftoff, knots, peak speed) and the error paths.
 */
#include "tests/test.h"

#include <math.h>

#include "analysis/predict.h"
#include "common/err.h"

static void hypersonic(struct predict_input *in, int j125)
{
	predict_input_init(in);
	in->empty_mass_kg = 0.680;
	in->diameter_m = 0.0620;
	in->cd = 0.48;
	in->rho_kg_m3 = predict_density_eq19(100.0, 1220.0);
	in->k_kg_per_m = 7.30e-4;
	if (j125) {
		in->thrust_n = 125.0;
		in->burn_time_s = 10.0;
		in->motor_mass_kg = 1.192;
		in->prop_mass_kg = 0.7205;
	} else {
		in->thrust_n = 65.0;
		in->burn_time_s = 10.8;
		in->motor_mass_kg = 0.755;
		in->prop_mass_kg = 0.378;
	}
}

static void opts(struct predict_numeric_options *o, int constant_mass, int constant_density)
{
	predict_numeric_options_init(o);
	o->thrust_model = PREDICT_THRUST_CONSTANT;
	o->constant_mass = constant_mass;
	o->constant_density = constant_density;
}

TEST(numeric_reproduces_closed_form)
{
	/* constant thrust, the closed form's masses, constant rho: within 1e-6 */
	for (int j = 0; j < 2; j++) {
		struct predict_input in;
		struct predict_result r;
		struct predict_numeric_options o;
		struct predict_numeric_result n;
		struct ad_error err = TEST_ERROR;

		hypersonic(&in, j);
		CHECK_INT(predict_closed_form(&in, &r, &err), 0);
		opts(&o, 1, 1);
		CHECK_INT(predict_numeric(&in, &o, &n, &err), 0);
		CHECK_REL(n.apogee_m, r.apogee_m, 1e-6);
		CHECK_REL(n.burnout_velocity_mps, r.burnout_velocity_mps, 1e-6);
		CHECK_REL(n.burnout_altitude_m, r.burnout_altitude_m, 1e-6);
		CHECK_REL(n.time_to_apogee_s, r.time_to_apogee_s, 1e-6);
		CHECK_REL(n.max_velocity_mps, r.burnout_velocity_mps, 1e-6);
		CHECK_NEAR(n.liftoff_time_s, 0.0, 0);
		CHECK_NEAR(n.burnout_time_s, in.burn_time_s, 0);
		predict_numeric_result_free(&n);
		/* also with k computed from rho, Cd, d */
		in.k_kg_per_m = 0;
		CHECK_INT(predict_closed_form(&in, &r, &err), 0);
		CHECK_INT(predict_numeric(&in, &o, &n, &err), 0);
		CHECK_REL(n.apogee_m, r.apogee_m, 1e-6);
		predict_numeric_result_free(&n);
	}
}

TEST(numeric_reference_table)
{
	/*
	 * reference/predictor.md: mass falling with burned impulse, constant
	 * rho: I65 2944 m, J125 4183 m (closed form +2.1 %, +2.9 % high);
	 * plus rho ~ exp(-h/10243): 3184 m, 4760 m (closed form -5.6 %,
	 * -9.6 %). Printed to the metre: tolerance 1 m.
	 */
	static const struct {
		int j125, constant_density;
		double apogee, cf_percent;
	} row[] = {
		{ 0, 1, 2944, 2.1 }, { 1, 1, 4183, 2.9 },
		{ 0, 0, 3184, -5.6 }, { 1, 0, 4760, -9.6 },
	};
	for (size_t i = 0; i < sizeof(row) / sizeof(row[0]); i++) {
		struct predict_input in;
		struct predict_result r;
		struct predict_numeric_options o;
		struct predict_numeric_result n;
		struct ad_error err = TEST_ERROR;

		hypersonic(&in, row[i].j125);
		CHECK_INT(predict_closed_form(&in, &r, &err), 0);
		opts(&o, 0, row[i].constant_density);
		CHECK_INT(predict_numeric(&in, &o, &n, &err), 0);
		CHECK_NEAR(n.apogee_m, row[i].apogee, 1.0);
		CHECK_NEAR((r.apogee_m / n.apogee_m - 1) * 100, row[i].cf_percent, 0.05);
		predict_numeric_result_free(&n);
	}
}

TEST(numeric_rocket_equation_without_drag)
{
	/*
	 * Constant thrust, mass falling linearly, no drag (k -> 0): the
	 * rocket equation v(t_b) = c ln(m0 / m_b) - g t_b with exhaust speed
	 * c = F t_b / m_prop, and coast apogee y_b + v_b^2 / 2g.
	 */
	struct predict_input in;
	struct predict_numeric_options o;
	struct predict_numeric_result n;
	struct ad_error err = TEST_ERROR;
	double m0, mb, c, vb, yb, g = 9.80665, tb;

	hypersonic(&in, 1);
	in.k_kg_per_m = 1e-15;
	tb = in.burn_time_s;
	m0 = in.empty_mass_kg + in.motor_mass_kg;
	mb = m0 - in.prop_mass_kg;
	c = in.thrust_n * tb / in.prop_mass_kg;
	vb = c * log(m0 / mb) - g * tb;
	/* y(t) = c t - c (m0/mdot - t) ln(m0/m(t)) ... integrated: */
	{
		double mdot = in.prop_mass_kg / tb;
		yb = c * tb - c * (mb / mdot) * log(m0 / mb) - 0.5 * g * tb * tb;
	}
	opts(&o, 0, 1);
	CHECK_INT(predict_numeric(&in, &o, &n, &err), 0);
	CHECK_REL(n.burnout_velocity_mps, vb, 1e-8);
	CHECK_REL(n.burnout_altitude_m, yb, 1e-8);
	CHECK_REL(n.apogee_m, yb + vb * vb / (2 * g), 1e-8);
	CHECK_REL(n.time_to_apogee_s, tb + vb / g, 1e-8);
	predict_numeric_result_free(&n);
}

TEST(numeric_curve_rectangle_matches_constant_model)
{
	/* a rectangle curve with a 1 ns ramp is the constant model */
	struct predict_input in;
	struct predict_numeric_options o;
	struct predict_numeric_result a, b;
	struct ad_error err = TEST_ERROR;
	double t[2], f[2];

	hypersonic(&in, 0);
	t[0] = 1e-9;
	f[0] = 65.0;
	t[1] = 10.8;
	f[1] = 65.0;
	opts(&o, 0, 0);
	CHECK_INT(predict_numeric(&in, &o, &a, &err), 0);
	o.thrust_model = PREDICT_THRUST_CURVE;
	o.curve_t_s = t;
	o.curve_f_n = f;
	o.curve_n = 2;
	CHECK_INT(predict_numeric(&in, &o, &b, &err), 0);
	/* the ramp changes the impulse by 3e-8 N s out of 702 */
	CHECK_REL(b.apogee_m, a.apogee_m, 1e-7);
	CHECK_REL(b.burnout_velocity_mps, a.burnout_velocity_mps, 1e-7);
	CHECK(b.liftoff_time_s > 0 && b.liftoff_time_s < 1e-9);
	predict_numeric_result_free(&a);
	predict_numeric_result_free(&b);
}

TEST(numeric_curve_ramp_liftoff_and_peak)
{
	/*
	 * Triangle curve: 0 -> 200 N at 1 s, down to 0 at 5 s. With constant
	 * mass m_avg and no drag: liftoff where 200 t = m g; the peak speed is
	 * where thrust has fallen to the weight again: F(t*) = m g, and
	 * v_max = (impulse above weight) / m. Then with drag: at the peak
	 * a = 0, F(t*) = m g + k v^2.
	 */
	struct predict_input in;
	struct predict_numeric_options o;
	struct predict_numeric_result n;
	struct ad_error err = TEST_ERROR;
	double t[2] = { 1.0, 5.0 }, f[2] = { 200.0, 0.0 };
	double m, g = 9.80665, w, t_up, t_down, imp;

	hypersonic(&in, 0);
	in.k_kg_per_m = 1e-15;
	m = in.empty_mass_kg + in.motor_mass_kg - 0.5 * in.prop_mass_kg;
	w = m * g;
	t_up = w / 200.0;
	t_down = 1.0 + 4.0 * (1.0 - w / 200.0);
	/* area of the triangle above the weight line */
	imp = 0.5 * 200.0 * 5.0 - w * 5.0 + 0.5 * w * t_up + 0.5 * w * (5.0 - t_down);
	predict_numeric_options_init(&o);
	o.curve_t_s = t;
	o.curve_f_n = f;
	o.curve_n = 2;
	o.constant_mass = 1;
	o.constant_density = 1;
	CHECK_INT(predict_numeric(&in, &o, &n, &err), 0);
	CHECK_REL(n.liftoff_time_s, t_up, 1e-9);
	CHECK_REL(n.max_velocity_time_s, t_down, 1e-7);
	CHECK_REL(n.max_velocity_mps, imp / m, 1e-8);
	CHECK(n.max_velocity_mps > n.burnout_velocity_mps);
	predict_numeric_result_free(&n);

	in.k_kg_per_m = 7.30e-4;
	o.constant_mass = 0;
	o.constant_density = 0;
	CHECK_INT(predict_numeric(&in, &o, &n, &err), 0);
	{
		/* a = 0 at the peak: F(t*) = m(t*) g + k(h*) v*^2 */
		double tp = n.max_velocity_time_s, F = 200.0 * (5.0 - tp) / 4.0;
		double burned = 0.5 * 200.0 * 1.0 + 0.5 * (200.0 + F) * (tp - 1.0);
		double mt = in.empty_mass_kg + in.motor_mass_kg - in.prop_mass_kg * burned / 500.0;
		double k = 7.30e-4 * exp(-n.max_velocity_altitude_m / 10243.0);
		CHECK_REL(F, mt * g + k * n.max_velocity_mps * n.max_velocity_mps, 1e-6);
	}
	predict_numeric_result_free(&n);
}

TEST(numeric_records_trajectory)
{
	struct predict_input in;
	struct predict_numeric_options o;
	struct predict_numeric_result n;
	struct ad_error err = TEST_ERROR;
	int monotonic = 1;

	hypersonic(&in, 1);
	opts(&o, 0, 0);
	o.record_steps = 1;
	CHECK_INT(predict_numeric(&in, &o, &n, &err), 0);
	CHECK(n.n_samples > 10);
	for (size_t i = 1; i < n.n_samples; i++)
		if (!(n.sample_t_s[i] > n.sample_t_s[i - 1]) || n.sample_alt_m[i] < n.sample_alt_m[i - 1])
			monotonic = 0;
	CHECK(monotonic);
	CHECK_NEAR(n.sample_alt_m[n.n_samples - 1], n.apogee_m, 0);
	CHECK_NEAR(n.sample_vel_mps[n.n_samples - 1], 0.0, 0);
	CHECK_NEAR(n.sample_t_s[0], 0.0, 0);
	predict_numeric_result_free(&n);
	CHECK(n.sample_t_s == NULL && n.n_samples == 0);
}

TEST(numeric_errors)
{
	struct predict_input in;
	struct predict_numeric_options o;
	struct predict_numeric_result n;
	struct ad_error err = TEST_ERROR;
	double t[3] = { 0.5, 1.0, 2.0 }, f[3] = { 8.0, 9.0, 0.0 };
	double tb[2] = { 1.0, 0.5 }, fb[2] = { 100.0, 0.0 };

	hypersonic(&in, 0);
	predict_numeric_options_init(&o);
	o.curve_t_s = t;
	o.curve_f_n = f;
	o.curve_n = 3;
	/* 9 N peak against a weight of 14 N falling to 10.4 N */
	CHECK_INT(predict_numeric(&in, &o, &n, &err), AD_ERR_NUMERIC);
	CHECK(strstr(err.msg, "no liftoff") != NULL);
	o.curve_t_s = tb;
	o.curve_f_n = fb;
	o.curve_n = 2;
	CHECK_INT(predict_numeric(&in, &o, &n, &err), AD_ERR_FORMAT);
	o.curve_n = 0;
	CHECK_INT(predict_numeric(&in, &o, &n, &err), AD_ERR_ARG);
	opts(&o, 1, 1);
	in.thrust_n = 10.0;
	CHECK_INT(predict_numeric(&in, &o, &n, &err), AD_ERR_NUMERIC);
	hypersonic(&in, 0);
	in.k_kg_per_m = 0;
	in.cd = 0;
	CHECK_INT(predict_numeric(&in, &o, &n, &err), AD_ERR_RANGE);
}

TEST(curve_average_5_percent_window)
{
	/*
	 * Trapezoid 0 -> 100 N over 1 s, flat to 4 s, down to 0 at 5 s: 5 %
	 * of peak is crossed at 0.05 s and 4.95 s; burn 4.9 s; window impulse
	 * = total 400 minus the two corner triangles 0.5 * 0.05 * 5 each.
	 */
	double t[3] = { 1.0, 4.0, 5.0 }, f[3] = { 100.0, 100.0, 0.0 };
	double avg, burn, win, tot;
	struct ad_error err = TEST_ERROR;

	CHECK_INT(predict_curve_average(t, f, 3, &avg, &burn, &win, &tot, &err), 0);
	CHECK_NEAR(tot, 400.0, 1e-12);
	CHECK_NEAR(burn, 4.9, 1e-12);
	CHECK_NEAR(win, 400.0 - 0.25, 1e-12);
	CHECK_NEAR(avg, 399.75 / 4.9, 1e-12);
	/* a curve ending above the threshold burns out at its last point */
	f[2] = 50.0;
	CHECK_INT(predict_curve_average(t, f, 3, &avg, &burn, NULL, NULL, &err), 0);
	CHECK_NEAR(burn, 5.0 - 0.05, 1e-12);
	f[2] = -1.0;
	CHECK_INT(predict_curve_average(t, f, 3, &avg, &burn, NULL, NULL, &err), AD_ERR_FORMAT);
	CHECK_INT(predict_curve_average(t, f, 0, &avg, &burn, NULL, NULL, &err), AD_ERR_FORMAT);
	t[1] = 0.5;
	f[2] = 0;
	CHECK_INT(predict_curve_average(t, f, 3, &avg, &burn, NULL, NULL, &err), AD_ERR_FORMAT);
}
