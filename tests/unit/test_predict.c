/*
 * Unit tests of the closed form (seed 000, eqs 1-19) against the
 * recomputed worked examples of reference/predictor.md (1e-9 relative,
 * the exact inputs it states) and against the article's printed table
 * within its rounding tolerances; Cd fits, optimum mass, delays,
 * Caporaso (seed 001), stability, and the error paths.
 */
#include "tests/test.h"

#include <math.h>

#include "analysis/predict.h"
#include "common/err.h"
#include "common/util.h"

/* The Hypersonic 2300 (seed 000): d = 0.0620 m, m_empty = 0.680 kg. */
static void hypersonic(struct predict_input *in, int j125)
{
	predict_input_init(in);
	in->empty_mass_kg = 0.680;
	in->diameter_m = 0.0620;
	in->cd = 0.48;
	in->rho_kg_m3 = predict_density_eq19(100.0, 1220.0);
	in->g_mps2 = 9.80665;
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

TEST(density_eq19_black_rock)
{
	/* 1.225 * 518.67 / 559.67 * exp(-1220 / 10243), reference: 1.007786 */
	CHECK_NEAR(predict_density_eq19(100.0, 1220.0), 1.007786, 5e-7);
	/* standard day at sea level is the formula's reference point */
	CHECK_NEAR(predict_density_eq19(59.0, 0.0), 1.225, 1e-12);
	/* the article's 1.008 */
	CHECK_NEAR(predict_density_eq19(100.0, 1220.0), 1.008, 5e-4);
}

TEST(drag_k_eq4)
{
	/*
	 * The reference's k = 7.3037e-4 is pi/8 * 1.008 (the article's
	 * rounded density) * 0.48 * 0.062^2; with the unrounded 1.007786 it
	 * is 7.30218e-4. Both round to the article's 0.000730.
	 */
	double k = predict_drag_k(predict_density_eq19(100.0, 1220.0), 0.48, 0.062);
	CHECK_NEAR(k, 0.39269908169872414 * 1.0077857845333544 * 0.48 * 0.003844, 1e-18);
	CHECK_NEAR(k, 7.30218e-4, 5e-10);
	CHECK_NEAR(predict_drag_k(1.008, 0.48, 0.062), 7.3037e-4, 5e-9);
	CHECK_NEAR(k, 0.000730, 5e-7);
}

TEST(speed_of_sound_100F)
{
	/* reference: a = 353.5 m/s at 100 F (seed 000: "approximately 354") */
	double a = predict_speed_of_sound(predict_fahrenheit_to_kelvin(100.0));
	CHECK_NEAR(a, 353.5, 0.05);
	CHECK_NEAR(predict_fahrenheit_to_kelvin(32.0), 273.15, 1e-12);
	/* ISA sea level 15 C: 340.29 m/s */
	CHECK_NEAR(predict_speed_of_sound(288.15), 340.29, 0.01);
}

/* Recomputed table of reference/predictor.md: g = 9.80665, k = 7.30e-4 fixed. */
TEST(worked_example_i65_recomputed)
{
	struct predict_input in;
	struct predict_result r;
	struct ad_error err = TEST_ERROR;

	hypersonic(&in, 0);
	in.k_kg_per_m = 7.30e-4;
	CHECK_INT(predict_closed_form(&in, &r, &err), 0);
	CHECK_REL(r.avg_boost_mass_kg, 1.246, 1e-12);
	CHECK_REL(r.burnout_mass_kg, 1.057, 1e-12);
	CHECK_REL(r.burnout_velocity_mps, 251.570408, 1e-9);
	CHECK_REL(r.burnout_altitude_m, 1776.809547, 1e-9);
	CHECK_REL(r.coast_time_s, 13.71170451, 1e-9);
	CHECK_REL(r.coast_height_m, 1228.51352, 1e-8);	/* printed to 9 digits */
	CHECK_REL(r.apogee_m, 3005.323068, 1e-9);
	CHECK_REL(r.time_to_apogee_s, 10.8 + 13.71170451, 1e-9);
	CHECK_NEAR(r.burnout_velocity_mps / 353.5, 0.712, 5e-4);
}

TEST(worked_example_j125_recomputed)
{
	struct predict_input in;
	struct predict_result r;
	struct ad_error err = TEST_ERROR;

	hypersonic(&in, 1);
	in.k_kg_per_m = 7.30e-4;
	CHECK_INT(predict_closed_form(&in, &r, &err), 0);
	CHECK_REL(r.avg_boost_mass_kg, 1.51175, 1e-12);
	CHECK_REL(r.burnout_mass_kg, 1.1515, 1e-12);
	CHECK_REL(r.burnout_velocity_mps, 370.6702295, 1e-9);
	CHECK_REL(r.burnout_altitude_m, 2497.514794, 1e-9);
	CHECK_REL(r.coast_time_s, 15.81605639, 1e-9);
	CHECK_REL(r.coast_height_m, 1806.688433, 1e-9);
	CHECK_REL(r.apogee_m, 4304.203227, 1e-9);
	CHECK_NEAR(r.burnout_velocity_mps / 353.5, 1.049, 5e-4);
}

/* Against the article's printed table (rounded): v_b +-0.5, y_b +-5, t_c +-0.05, apogee +-1.5. */
TEST(article_table_printed_values)
{
	static const struct {
		int j125;
		double m, mb, vb, yb, tc, ya, ya_ft;
	} row[] = {
		{ 0, 1.246, 1.057, 252, 1780, 13.7, 3006, 9862 },
		{ 1, 1.512, 1.152, 371, 2500, 15.8, 4305, 14120 },
	};
	for (size_t i = 0; i < AD_ARRAY_SIZE(row); i++) {
		struct predict_input in;
		struct predict_result r;
		struct ad_error err = TEST_ERROR;

		hypersonic(&in, row[i].j125);
		in.k_kg_per_m = 0.000730;
		CHECK_INT(predict_closed_form(&in, &r, &err), 0);
		CHECK_NEAR(r.avg_boost_mass_kg, row[i].m, 5e-4);
		CHECK_NEAR(r.burnout_mass_kg, row[i].mb, 5e-4);
		CHECK_NEAR(r.burnout_velocity_mps, row[i].vb, 0.5);
		CHECK_NEAR(r.burnout_altitude_m, row[i].yb, 5.0);
		CHECK_NEAR(r.coast_time_s, row[i].tc, 0.05);
		CHECK_NEAR(r.apogee_m, row[i].ya, 1.5);
		CHECK_NEAR(r.apogee_m / AD_FT_M, row[i].ya_ft, 1.5 / AD_FT_M);
	}
}

TEST(article_apogees_exact_with_g98_rounded_masses)
{
	/* reference: the printed apogees to the digit need g = 9.8 and masses as printed */
	struct predict_input in;
	struct predict_result r;
	struct ad_error err = TEST_ERROR;

	hypersonic(&in, 0);
	in.k_kg_per_m = 0.000730;
	in.g_mps2 = 9.8;
	CHECK_INT(predict_closed_form(&in, &r, &err), 0);
	CHECK_NEAR(r.apogee_m, 3006.05, 0.01);
	/* J125 with m = 1.512, m_b = 1.152 as printed: motor mass so that both round */
	hypersonic(&in, 1);
	in.k_kg_per_m = 0.000730;
	in.g_mps2 = 9.8;
	in.motor_mass_kg = 1.192;
	in.prop_mass_kg = 2.0 * (1.512 - 1.152);
	in.empty_mass_kg = 1.152 - 1.192 + in.prop_mass_kg;
	CHECK_INT(predict_closed_form(&in, &r, &err), 0);
	CHECK_NEAR(r.avg_boost_mass_kg, 1.512, 1e-12);
	CHECK_NEAR(r.burnout_mass_kg, 1.152, 1e-12);
	CHECK_NEAR(r.apogee_m, 4305.11, 0.01);
}

TEST(closed_form_consistent_with_eq18_and_state)
{
	/* eq 18 (apogee from the inputs alone) and eqs 15/16 at t_apogee */
	struct predict_input in;
	struct predict_result r;
	struct ad_error err = TEST_ERROR;
	double y, v, m, mb, k, g, w, x, eq18;

	hypersonic(&in, 1);
	CHECK_INT(predict_closed_form(&in, &r, &err), 0);
	m = r.avg_boost_mass_kg;
	mb = r.burnout_mass_kg;
	k = r.k_kg_per_m;
	g = in.g_mps2;
	w = in.thrust_n - m * g;
	x = sqrt(w * k) * in.burn_time_s / m;
	eq18 = m / k * log(cosh(x)) + mb / (2 * k) * log(w / (mb * g) * tanh(x) * tanh(x) + 1);
	CHECK_REL(r.apogee_m, eq18, 1e-12);
	predict_state_at(&in, &r, r.time_to_apogee_s, &y, &v);
	CHECK_REL(y, r.apogee_m, 1e-12);
	CHECK_NEAR(v, 0.0, 1e-9);
	predict_state_at(&in, &r, in.burn_time_s, &y, &v);
	CHECK_REL(y, r.burnout_altitude_m, 1e-12);
	CHECK_REL(v, r.burnout_velocity_mps, 1e-12);
	/* just after burnout eq 15 continues eq 6 (eq 12 check of the article) */
	predict_state_at(&in, &r, in.burn_time_s + 1e-9, &y, &v);
	CHECK_REL(v, r.burnout_velocity_mps, 1e-8);
	/* descent from rest: 2 s after apogee ~ free fall minus a little drag */
	predict_state_at(&in, &r, r.time_to_apogee_s + 2.0, &y, &v);
	CHECK(v < 0.0 && v > -2.0 * g);
	CHECK_NEAR(r.apogee_m - y, 0.5 * g * 4.0, 0.5);
}

TEST(cd_fit_tracked_3006)
{
	struct predict_input in;
	struct predict_result r;
	struct ad_error err = TEST_ERROR;
	double cd = 0;

	/*
	 * The reference's 0.47954 (g = 9.80665) and 0.47977 (g = 9.8) are
	 * for the article's rounded rho = 1.008; k depends on rho Cd only,
	 * so with eq 19's unrounded 1.007786 Cd is 1.008/1.007786 larger.
	 */
	hypersonic(&in, 0);
	in.rho_kg_m3 = 1.008;
	CHECK_INT(predict_fit_cd(&in, 3006.0, &cd, &err), 0);
	CHECK_NEAR(cd, 0.47954, 5e-6);
	CHECK_NEAR(cd, 0.48, 0.005);
	/* the fitted Cd gives the tracked apogee back */
	in.cd = cd;
	CHECK_INT(predict_closed_form(&in, &r, &err), 0);
	CHECK_NEAR(r.apogee_m, 3006.0, 1e-7);
	in.g_mps2 = 9.8;
	CHECK_INT(predict_fit_cd(&in, 3006.0, &cd, &err), 0);
	CHECK_NEAR(cd, 0.47977, 5e-6);
	hypersonic(&in, 0);
	CHECK_INT(predict_fit_cd(&in, 3006.0, &cd, &err), 0);
	CHECK_NEAR(cd, 0.47954 * 1.008 / predict_density_eq19(100.0, 1220.0), 5e-6);
}

TEST(cd_fit_unreachable_and_fixed_k)
{
	struct predict_input in;
	struct ad_error err = TEST_ERROR;
	double cd;

	hypersonic(&in, 0);
	/* vacuum apogee of the I65 flight is about 12.6 km */
	CHECK_INT(predict_fit_cd(&in, 20000.0, &cd, &err), AD_ERR_NUMERIC);
	CHECK(strstr(err.msg, "without drag") != NULL);
	CHECK_INT(predict_fit_cd(&in, -5.0, &cd, &err), AD_ERR_RANGE);
	in.k_kg_per_m = 7.3e-4;
	CHECK_INT(predict_fit_cd(&in, 3006.0, &cd, &err), AD_ERR_ARG);
}

TEST(cd_least_squares_flights)
{
	/*
	 * Three synthetic flights of one vehicle with different motors and
	 * sites, apogees made with Cd 0.45, 0.50, 0.55: each single fit
	 * must return its Cd; the least-squares Cd lies between and has
	 * zero gradient; one flight alone returns that flight's Cd.
	 */
	struct predict_flight f[3];
	struct predict_cd_fit fit;
	struct ad_error err = TEST_ERROR;
	double cds[3], want[3] = { 0.45, 0.50, 0.55 };

	for (int i = 0; i < 3; i++) {
		struct predict_result r;
		hypersonic(&f[i].in, i == 1);
		f[i].in.rho_kg_m3 = predict_density_eq19(60.0 + 20 * i, 300.0 * i);
		f[i].in.cd = want[i];
		CHECK_INT(predict_closed_form(&f[i].in, &r, &err), 0);
		f[i].apogee_m = r.apogee_m;
		f[i].sigma_m = 0;
	}
	CHECK_INT(predict_fit_cd_flights(f, 3, &fit, cds, &err), 0);
	for (int i = 0; i < 3; i++)
		CHECK_NEAR(cds[i], want[i], 1e-9);
	CHECK_NEAR(fit.cd_min, 0.45, 1e-9);
	CHECK_NEAR(fit.cd_max, 0.55, 1e-9);
	CHECK_NEAR(fit.cd_mean, 0.50, 1e-9);
	CHECK_NEAR(fit.cd_stddev, 0.05, 1e-9);
	CHECK(fit.cd > 0.45 && fit.cd < 0.55);
	CHECK(fit.cd_stderr > 0.0);
	CHECK(fit.rms_residual_m > 0.0);
	{
		/*
		 * An independent minimisation of the same sum: golden section
		 * over [0.45, 0.55] by 120 steps (interval 1e-26), no GSL.
		 */
		double a = 0.45, b = 0.55, gr = (sqrt(5.0) - 1) / 2;
		for (int it = 0; it < 120; it++) {
			double c = b - gr * (b - a), d = a + gr * (b - a), sc = 0, sd = 0;
			for (int i = 0; i < 3; i++) {
				struct predict_result r;
				struct predict_input in = f[i].in;
				in.cd = c;
				predict_closed_form(&in, &r, &err);
				sc += (r.apogee_m - f[i].apogee_m) * (r.apogee_m - f[i].apogee_m);
				in.cd = d;
				predict_closed_form(&in, &r, &err);
				sd += (r.apogee_m - f[i].apogee_m) * (r.apogee_m - f[i].apogee_m);
			}
			if (sc < sd)
				b = d;
			else
				a = c;
		}
		CHECK_NEAR(fit.cd, 0.5 * (a + b), 1e-7);
	}
	/* identical flights: exactly their Cd, no spread */
	f[1] = f[0];
	f[2] = f[0];
	CHECK_INT(predict_fit_cd_flights(f, 3, &fit, NULL, &err), 0);
	CHECK_NEAR(fit.cd, 0.45, 1e-9);
	CHECK_NEAR(fit.cd_stddev, 0.0, 1e-9);
	/* one tracked flight of the article, with its 1.2 % tracking error */
	hypersonic(&f[0].in, 0);
	f[0].in.rho_kg_m3 = 1.008;
	f[0].apogee_m = 3006.0;
	f[0].sigma_m = 0.012 * 3006.0;
	CHECK_INT(predict_fit_cd_flights(f, 1, &fit, NULL, &err), 0);
	CHECK_NEAR(fit.cd, 0.47954, 5e-6);
	CHECK(fit.cd_stderr > 0.005 && fit.cd_stderr < 0.05);
	CHECK_INT(predict_fit_cd_flights(f, 0, &fit, NULL, &err), AD_ERR_NOTFOUND);
}

TEST(optimum_mass_i65_j125)
{
	/* reference: k fixed; I65 0.0299 kg -> 3278.1 m; J125 0.3814 kg -> 4342.8 m */
	struct predict_input in;
	struct ad_error err = TEST_ERROR;
	double me, ya;
	int bound;

	hypersonic(&in, 0);
	in.k_kg_per_m = 7.30e-4;
	CHECK_INT(predict_optimum_mass(&in, &me, &ya, &bound, &err), 0);
	CHECK_NEAR(me, 0.0299, 5e-5);
	CHECK_NEAR(ya, 3278.1, 0.05);
	CHECK_INT(bound, 0);
	hypersonic(&in, 1);
	in.k_kg_per_m = 7.30e-4;
	CHECK_INT(predict_optimum_mass(&in, &me, &ya, &bound, &err), 0);
	CHECK_NEAR(me, 0.3814, 5e-5);
	CHECK_NEAR(ya, 4342.8, 0.05);
	{
		/* a maximum: both neighbours lower */
		struct predict_result r;
		in.empty_mass_kg = me + 1e-3;
		predict_closed_form(&in, &r, &err);
		CHECK(r.apogee_m < ya);
		in.empty_mass_kg = me - 1e-3;
		predict_closed_form(&in, &r, &err);
		CHECK(r.apogee_m < ya);
	}
}

TEST(optimum_mass_at_zero_bound)
{
	/* an overweight motor case with little thrust: lightest airframe wins at 0 */
	struct predict_input in;
	struct ad_error err = TEST_ERROR;
	double me, ya;
	int bound;
	struct predict_result r0, r1;

	hypersonic(&in, 0);
	in.k_kg_per_m = 7.30e-4;
	in.motor_mass_kg = 3.0;
	in.prop_mass_kg = 0.378;
	CHECK_INT(predict_optimum_mass(&in, &me, &ya, &bound, &err), 0);
	in.empty_mass_kg = 0.0;
	predict_closed_form(&in, &r0, &err);
	in.empty_mass_kg = 1e-4;
	predict_closed_form(&in, &r1, &err);
	CHECK(r0.apogee_m > r1.apogee_m);
	CHECK_INT(bound, 1);
	CHECK_NEAR(me, 0.0, 0);
	CHECK_NEAR(ya, r0.apogee_m, 1e-9);
}

TEST(delays_parse_and_nearest)
{
	double d[8], delay, y, v;
	struct predict_input in;
	struct predict_result r;
	struct ad_error err = TEST_ERROR;

	CHECK_INT(predict_parse_delays("5-10-15", d, 8), 3);
	CHECK_NEAR(d[2], 15, 0);
	CHECK_INT(predict_parse_delays("14,6,10", d, 8), 3);
	CHECK_NEAR(d[0], 6, 0);
	CHECK_INT(predict_parse_delays("P", d, 8), 0);
	CHECK_INT(predict_parse_delays("0", d, 8), 0);
	CHECK_INT(predict_parse_delays("", d, 8), 0);
	CHECK_INT(predict_parse_delays("6-P", d, 8), 1);
	CHECK_INT(predict_parse_delays("5--10", d, 8), AD_ERR_FORMAT);
	CHECK_INT(predict_parse_delays("5-", d, 8), AD_ERR_FORMAT);
	CHECK_INT(predict_parse_delays("5-x", d, 8), AD_ERR_FORMAT);

	/* the article's I65-15: coast 13.7 s, the 15 s delay ejects 1.3 s after apogee */
	hypersonic(&in, 0);
	in.k_kg_per_m = 7.30e-4;
	CHECK_INT(predict_closed_form(&in, &r, &err), 0);
	CHECK_INT(predict_parse_delays("6-10-15", d, 8), 3);
	CHECK_INT(predict_nearest_delay(&in, &r, d, 3, &delay, &y, &v), 2);
	CHECK_NEAR(delay, 15.0, 0);
	{
		/* falling from rest for tau = 1.288 s against drag: v = -v_tc tanh(w tau) */
		double tau = 15.0 - 13.71170451;
		double vtc = sqrt(1.057 * 9.80665 / 7.30e-4), w = sqrt(9.80665 * 7.30e-4 / 1.057);
		CHECK_REL(v, -vtc * tanh(w * tau), 1e-9);
		CHECK_REL(y, 3005.323068 - 1.057 / 7.30e-4 * log(cosh(w * tau)), 1e-9);
	}
	/* 10 s delay: before apogee, eqs 15/16 */
	CHECK_INT(predict_nearest_delay(&in, &r, d, 2, &delay, &y, &v), 1);
	{
		double w = sqrt(9.80665 * 7.30e-4 / 1.057), vtc = sqrt(1.057 * 9.80665 / 7.30e-4);
		double c = w * (13.71170451 - 10.0);
		CHECK_REL(v, vtc * tan(c), 1e-8);
		CHECK_REL(y, 1776.809547 + 1.057 / 7.30e-4 *
				     log(cos(c) / cos(w * 13.71170451)), 1e-9);
	}
	CHECK_INT(predict_nearest_delay(&in, &r, d, 0, &delay, &y, &v), AD_ERR_NOTFOUND);
}

TEST(caporaso_vb_366)
{
	/*
	 * Seed 001 sample: F 12.8 oz, t_b 1.4 s, m 0.0359 and m_b 0.0317
	 * oz s^2/ft, his k = 3.05e-5 oz s^2/ft^2, g 32.2: V_b = 366 ft/s.
	 */
	struct predict_caporaso c;
	struct ad_error err = TEST_ERROR;

	CHECK_INT(predict_caporaso(12.8, 0.0359, 0.0317, 3.05e-5, 1.4, 32.2, &c, &err), 0);
	CHECK_NEAR(c.burnout_velocity, 366.0, 0.5);
	/* recomputed (his X_b = 351 and H_c = 910 do not follow from his inputs) */
	CHECK_NEAR(c.burnout_altitude, 283.675, 0.01);
	CHECK_NEAR(c.coast_height, 836.428, 0.01);
	CHECK_NEAR(c.apogee, 283.675 + 836.428, 0.02);
	/*
	 * His k does not follow from d = 0.710 in, Cd 0.5 at sea level:
	 * 1/2 rho A Cd in SI, converted to oz s^2/ft^2 (1 ozf = 0.27801385 N),
	 * is 2.614e-5 (reference), not 3.05e-5.
	 */
	{
		double d = 0.710 * 0.0254, k_si = 0.5 * 1.225 * AD_PI / 4 * d * d * 0.5;
		double k_oz = k_si / 0.27801385 * AD_FT_M * AD_FT_M;
		CHECK_NEAR(k_oz, 2.614e-5, 0.005e-5);
	}
	CHECK_INT(predict_caporaso(0.5, 0.0359, 0.0317, 3.05e-5, 1.4, 32.2, &c, &err),
		  AD_ERR_NUMERIC);
	CHECK(strstr(err.msg, "no liftoff") != NULL);
	CHECK_INT(predict_caporaso(12.8, 0.0359, 0.0317, 0, 1.4, 32.2, &c, &err), AD_ERR_RANGE);
}

TEST(caporaso_close_to_closed_form_for_small_drag)
{
	/* both are exact without drag: compare at a tiny k in SI */
	struct predict_caporaso c;
	struct predict_input in;
	struct predict_result r;
	struct ad_error err = TEST_ERROR;

	hypersonic(&in, 0);
	in.k_kg_per_m = 1e-9;
	CHECK_INT(predict_closed_form(&in, &r, &err), 0);
	CHECK_INT(predict_caporaso(65, r.avg_boost_mass_kg, r.burnout_mass_kg, 1e-9, 10.8,
				   9.80665, &c, &err), 0);
	CHECK_REL(c.burnout_velocity, r.burnout_velocity_mps, 1e-5);
	CHECK_REL(c.apogee, r.apogee_m, 1e-5);
	CHECK_REL(c.coast_time_s, r.coast_time_s, 1e-5);
}

TEST(errors_no_liftoff_and_bad_inputs)
{
	struct predict_input in;
	struct predict_result r;
	struct ad_error err = TEST_ERROR;

	hypersonic(&in, 0);
	in.thrust_n = 12.0;	/* 1.246 kg x g = 12.22 N */
	CHECK_INT(predict_closed_form(&in, &r, &err), AD_ERR_NUMERIC);
	CHECK(strstr(err.msg, "no liftoff") != NULL);
	CHECK_INT(ad_exit_status(AD_ERR_NUMERIC), 2);

	hypersonic(&in, 0);
	in.cd = 0.0;
	CHECK_INT(predict_closed_form(&in, &r, &err), AD_ERR_RANGE);
	CHECK(strstr(err.msg, "drag coefficient") != NULL);
	in.cd = -0.4;
	CHECK_INT(predict_closed_form(&in, &r, &err), AD_ERR_RANGE);

	hypersonic(&in, 0);
	in.empty_mass_kg = -0.1;
	CHECK_INT(predict_closed_form(&in, &r, &err), AD_ERR_RANGE);
	CHECK(strstr(err.msg, "empty mass") != NULL);
	hypersonic(&in, 0);
	in.diameter_m = 0.0;	/* missing */
	CHECK_INT(predict_closed_form(&in, &r, &err), AD_ERR_RANGE);
	CHECK(strstr(err.msg, "diameter") != NULL);
	hypersonic(&in, 0);
	in.burn_time_s = 0.0;
	CHECK_INT(predict_closed_form(&in, &r, &err), AD_ERR_RANGE);
	hypersonic(&in, 0);
	in.prop_mass_kg = 0.9;	/* more than the motor */
	CHECK_INT(predict_closed_form(&in, &r, &err), AD_ERR_RANGE);
	hypersonic(&in, 0);
	in.rho_kg_m3 = NAN;
	CHECK_INT(predict_closed_form(&in, &r, &err), AD_ERR_RANGE);
	hypersonic(&in, 0);
	in.g_mps2 = -9.8;
	CHECK_INT(predict_closed_form(&in, &r, &err), AD_ERR_RANGE);
}

TEST(warnings_low_thrust_to_weight)
{
	struct predict_input in;
	struct predict_result r;
	struct ad_error err = TEST_ERROR;

	hypersonic(&in, 0);
	/* I65: 65 / (1.435 x 9.80665) = 4.62 < 5 */
	CHECK_INT(predict_closed_form(&in, &r, &err), 0);
	CHECK_NEAR(r.thrust_to_weight, 65.0 / (1.435 * 9.80665), 1e-12);
	CHECK(r.warnings & PREDICT_WARN_LOW_TW);
	CHECK(!(r.warnings & PREDICT_WARN_STICKS));
	hypersonic(&in, 1);
	CHECK_INT(predict_closed_form(&in, &r, &err), 0);
	CHECK(!(r.warnings & PREDICT_WARN_LOW_TW));
	/* F between the average and the launch weight: flies in the model, not on the pad */
	hypersonic(&in, 0);
	in.thrust_n = 13.0;	/* m g = 12.22 N, m0 g = 14.07 N */
	CHECK_INT(predict_closed_form(&in, &r, &err), 0);
	CHECK(r.warnings & PREDICT_WARN_STICKS);
}

TEST(lncosh_large_argument_no_overflow)
{
	/* a huge k: a t_b ~ 1e3, cosh overflows a double; result stays finite */
	struct predict_input in;
	struct predict_result r;
	struct ad_error err = TEST_ERROR;

	hypersonic(&in, 1);
	in.k_kg_per_m = 10.0;
	CHECK_INT(predict_closed_form(&in, &r, &err), 0);
	CHECK(isfinite(r.apogee_m) && r.apogee_m > 0);
	/* at terminal speed the whole boost: y_b ~ v_t t_b - (m/k) ln 2 */
	CHECK_REL(r.burnout_altitude_m,
		  r.boost_terminal_mps * 10.0 - r.avg_boost_mass_kg / 10.0 * log(2.0), 1e-9);
}

TEST(stability_dtv1_reference)
{
	/*
	 * Mandell's DTV-1 at 15 m/s (reference/dynamic-stability.md): C1 =
	 * 0.146 N m, C2 = 1.575e-3 N m s, I_L = 9.1e-4 -> w_n 12.68 rad/s,
	 * zeta 0.0683. K1 = C1 / (1/2 rho V^2), K2 = C2 / (1/2 rho V).
	 */
	struct predict_stability_vehicle v = { 9.1e-4, 0, 0, 0 };
	struct predict_stability_point p, p2;
	struct ad_error err = TEST_ERROR;
	double rho = 1.225, V = 15.0;

	v.k1_m3 = 0.146 / (0.5 * rho * V * V);
	v.k2_m4 = 1.575e-3 / (0.5 * rho * V);
	CHECK_INT(predict_stability_at(&v, V, rho, 0.0, &p, &err), 0);
	/* 12.666 from these rounded C1 and I_L; the reference prints 12.68 */
	CHECK_NEAR(p.natural_freq_rad_s, sqrt(0.146 / 9.1e-4), 1e-12);
	CHECK_NEAR(p.natural_freq_rad_s, 12.68, 0.015);
	CHECK_NEAR(p.natural_freq_hz, 2.02, 0.005);
	CHECK_NEAR(p.damping_ratio, 0.0683, 0.0002);
	CHECK_INT(p.band, PREDICT_BAND_OK);
	/* C1(2V) = 4 C1(V), C2(2V) = 2 C2(V), zeta unchanged */
	CHECK_INT(predict_stability_at(&v, 2 * V, rho, 0.0, &p2, &err), 0);
	CHECK_REL(p2.c1_nm_per_rad, 4 * p.c1_nm_per_rad, 1e-12);
	CHECK_REL(p2.c2_nms_per_rad, 2 * p.c2_nms_per_rad, 1e-12);
	CHECK_REL(p2.damping_ratio, p.damping_ratio, 1e-12);
	/* zeta scales with sqrt(rho) */
	CHECK_INT(predict_stability_at(&v, V, rho / 4, 0.0, &p2, &err), 0);
	CHECK_REL(p2.damping_ratio, p.damping_ratio / 2, 1e-12);
	/* jet damping mdot L^2 adds to C2 */
	v.nozzle_to_cg_m = 0.2;
	CHECK_INT(predict_stability_at(&v, V, rho, 0.05, &p2, &err), 0);
	CHECK_REL(p2.c2_jet_nms_per_rad, 0.05 * 0.04, 1e-12);
	CHECK_REL(p2.c2_nms_per_rad, 1.575e-3 + 0.002, 1e-9);
	/* bands */
	v.nozzle_to_cg_m = 0;
	v.k2_m4 = 0.01 * 2 * sqrt(0.146 * 9.1e-4) / (0.5 * rho * V);
	predict_stability_at(&v, V, rho, 0, &p2, &err);
	CHECK_INT(p2.band, PREDICT_BAND_SEVERE);
	v.k2_m4 *= 3;
	predict_stability_at(&v, V, rho, 0, &p2, &err);
	CHECK_INT(p2.band, PREDICT_BAND_MARGINAL);
	v.k2_m4 = 0;
	predict_stability_at(&v, V, rho, 0, &p2, &err);
	CHECK_INT(p2.band, PREDICT_BAND_DIVERGENT);
	v.k2_m4 = 200 * 2 * sqrt(0.146 * 9.1e-4) / (0.5 * rho * V);
	predict_stability_at(&v, V, rho, 0, &p2, &err);
	CHECK_INT(p2.band, PREDICT_BAND_OVERDAMPED);
	v.k1_m3 = -1e-3;
	predict_stability_at(&v, V, rho, 0, &p2, &err);
	CHECK_INT(p2.band, PREDICT_BAND_UNSTABLE);
	CHECK_STR(predict_band_name(PREDICT_BAND_MARGINAL), "marginal");
	v.inertia_kgm2 = 0;
	CHECK_INT(predict_stability_at(&v, V, rho, 0, &p2, &err), AD_ERR_RANGE);
}

TEST(guide_exit_inverts_eq8)
{
	struct predict_input in;
	struct predict_result r;
	struct ad_error err = TEST_ERROR;
	double t, v, y, vv;

	hypersonic(&in, 1);
	CHECK_INT(predict_closed_form(&in, &r, &err), 0);
	CHECK_INT(predict_guide_exit(&in, &r, 1.8, &t, &v, &err), 0);
	predict_state_at(&in, &r, t, &y, &vv);
	CHECK_NEAR(y, 1.8, 1e-9);
	CHECK_REL(v, vv, 1e-9);
	/* nearly drag-free there: v = sqrt(2 a L), a = F/m - g */
	CHECK_REL(v, sqrt(2 * (125 / 1.51175 - 9.80665) * 1.8), 1e-3);
	CHECK_INT(predict_guide_exit(&in, &r, 0, &t, &v, &err), AD_ERR_RANGE);
	CHECK_INT(predict_guide_exit(&in, &r, 1e5, &t, &v, &err), AD_ERR_RANGE);
}
