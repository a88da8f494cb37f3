/*
 * predict_numeric on the real ThrustCurve curves of fixtures/motors with
 * the article's Hypersonic 2300 (reference/predictor.md: real curves are
 * front-loaded; peak speeds 280-409 m/s, J125W transonic), and the
 * closed form's motor from those curves against `aerodaq thrust`'s own
 * reduction (thrust_burn_window).
 */
#include "tests/test.h"

#include <math.h>

#include "common/format/motor.h"
#include "analysis/predict.h"
#include "analysis/thrust.h"
#include "common/err.h"

static void article_vehicle(struct predict_input *in, int j125)
{
	predict_input_init(in);
	in->empty_mass_kg = 0.680;
	in->diameter_m = 0.0620;
	in->rho_kg_m3 = predict_density_eq19(100.0, 1220.0);
	in->k_kg_per_m = 7.30e-4;
	in->motor_mass_kg = j125 ? 1.192 : 0.755;
	in->prop_mass_kg = j125 ? 0.7205 : 0.378;
}

TEST(real_curves_front_loaded_peak_speeds)
{
	static const struct {
		const char *file;
		int j125;
		double peak_mps;
	} m[] = {
		{ "motors/AeroTech_I65W.eng", 0, 280.0 },
		{ "motors/AeroTech_J125W.eng", 1, 409.0 },
	};
	for (size_t i = 0; i < 2; i++) {
		struct motor_curve c;
		struct predict_input in;
		struct predict_numeric_options o;
		struct predict_numeric_result n;
		struct ad_error err = TEST_ERROR;

		motor_curve_init(&c);
		CHECK_INT(motor_read_eng(test_fixture(m[i].file), 0, &c, NULL, &err), 0);
		article_vehicle(&in, m[i].j125);
		predict_numeric_options_init(&o);
		o.curve_t_s = c.t_s;
		o.curve_f_n = c.f_n;
		o.curve_n = c.n;
		CHECK_INT(predict_numeric(&in, &o, &n, &err), 0);
		/* reference: peak speeds 280 and 409 m/s, printed to the m/s */
		CHECK_NEAR(n.max_velocity_mps, m[i].peak_mps, 1.0);
		/* the end of thrust far below the peak, and the peak inside the burn */
		CHECK(n.burnout_velocity_mps < 0.7 * n.max_velocity_mps);
		CHECK(n.max_velocity_time_s > 0.0 && n.max_velocity_time_s < n.burnout_time_s);
		CHECK_NEAR(n.burnout_time_s, c.t_s[c.n - 1], 0);
		if (m[i].j125)	/* Mach 1.16 at 100 F: constant Cd invalid */
			CHECK(n.max_velocity_mps / predict_speed_of_sound(
				      predict_fahrenheit_to_kelvin(100.0)) > 1.1);
		predict_numeric_result_free(&n);
		motor_curve_free(&c);
	}
}

TEST(curve_average_matches_thrust_reduction)
{
	/* the same window as thrust_burn_window on the curve with its (0,0) */
	const char *files[] = { "motors/AeroTech_F32T.eng", "motors/AeroTech_K550W.eng",
				"motors/AeroTech_M1297W.eng" };
	for (size_t i = 0; i < 3; i++) {
		struct motor_curve c;
		struct ad_error err = TEST_ERROR;
		double avg, burn, win, tot, t[64], f[64], on, off, w2;

		motor_curve_init(&c);
		CHECK_INT(motor_read_eng(test_fixture(files[i]), 0, &c, NULL, &err), 0);
		CHECK_INT(predict_curve_average(c.t_s, c.f_n, c.n, &avg, &burn, &win, &tot, &err), 0);
		CHECK(c.n + 1 <= 64);
		t[0] = 0;
		f[0] = 0;
		for (size_t k = 0; k < c.n && k < 63; k++) {
			t[k + 1] = c.t_s[k];
			f[k + 1] = c.f_n[k];
		}
		CHECK_INT(thrust_burn_window(t, f, c.n + 1, 0.05, &on, &off, &w2, NULL, NULL), 0);
		CHECK_NEAR(burn, off - on, 1e-12);
		CHECK_NEAR(avg * burn, w2, 1e-9);
		CHECK_REL(tot, motor_total_impulse(&c), 1e-12);
		CHECK(win < tot);
		motor_curve_free(&c);
	}
}
