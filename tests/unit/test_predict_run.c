/*
 * Unit tests of analysis/predict_run.c: the whole report against the
 * worked examples of reference/predictor.md (the Hypersonic 2300 with the
 * I65 and J125 at Black Rock, 100 F and 1220 m), the comparisons against
 * the integrator with the closed form's own assumptions (0 %), the Cd fit
 * from one apogee and over flights with their own sites (eq 19), the
 * sweep, and Mandell's stability along the flight (DTV-1 numbers).
 */
#include "tests/test.h"

#include <math.h>

#include "analysis/predict_run.h"
#include "common/err.h"
#include "common/util.h"

static void request(struct predict_run_request *q, int j125)
{
	memset(q, 0, sizeof(*q));
	if (j125) {
		q->motor = (struct predict_run_motor){ .thrust_n = 125.0, .burn_time_s = 10.0,
						       .motor_mass_kg = 1.192, .prop_mass_kg = 0.7205 };
	} else {
		q->motor = (struct predict_run_motor){ .thrust_n = 65.0, .burn_time_s = 10.8,
						       .motor_mass_kg = 0.755, .prop_mass_kg = 0.378 };
	}
	q->vehicle = (struct predict_run_vehicle){ .empty_mass_kg = 0.680, .diameter_m = 0.0620,
						   .cd = 0.48, .k_kg_per_m = NAN,
						   .inertia_kgm2 = NAN, .k1_m3 = NAN, .k2_m4 = NAN,
						   .nozzle_cg_m = NAN, .guide_length_m = NAN };
	q->temp_f = 100.0;
	q->rho_kg_m3 = predict_density_eq19(100.0, 1220.0);
	q->g_mps2 = AD_G0;
	q->fit_apogee_m = NAN;
}

TEST(worked_example_with_mach_and_delay)
{
	static const double delays[] = { 6, 10, 14 };
	struct predict_run_request q;
	struct predict_run_report o;
	struct ad_error err = TEST_ERROR;

	request(&q, 0);
	q.vehicle.k_kg_per_m = 7.30e-4;
	q.motor.delays_s = delays;
	q.motor.n_delays = 3;
	CHECK_INT(predict_run(&q, &o, &err), 0);
	CHECK_REL(o.r.apogee_m, 3005.323068, 1e-9);
	CHECK_NEAR(o.mach, 0.712, 5e-4);
	CHECK_NEAR(o.sound_mps, 353.5, 0.1);
	/* coast 13.71 s: the 14 s delay, just after apogee, falling */
	CHECK_NEAR(o.delay_s, 14, 0);
	CHECK(o.deploy_vel_mps < 0);
	CHECK_INT(o.n_warnings, 1);	/* thrust-to-weight 65 / (1.435 g) = 4.6 < 5 */
	CHECK(strstr(o.warnings[0], "thrust-to-weight") != NULL);
	CHECK_INT(o.n_stab, 0);
	predict_run_free(&o);
	/* the J125 is supersonic at burnout: Mach 1.049 */
	request(&q, 1);
	q.vehicle.k_kg_per_m = 7.30e-4;
	CHECK_INT(predict_run(&q, &o, &err), 0);
	CHECK_REL(o.r.apogee_m, 4304.203227, 1e-9);
	CHECK_NEAR(o.mach, 1.049, 5e-4);
	CHECK(o.n_warnings >= 1 && strstr(o.warnings[0], "Mach 1.05") != NULL);
	CHECK(isnan(o.delay_s));
	predict_run_free(&o);
}

TEST(comparisons_against_the_integrator)
{
	struct predict_run_request q;
	struct predict_run_report o;
	struct ad_error err = TEST_ERROR;

	/* the integrator with the closed form's assumptions: the same numbers */
	request(&q, 0);
	q.numeric = q.const_thrust = q.const_mass = q.const_rho = 1;
	q.caporaso = 1;
	CHECK_INT(predict_run(&q, &o, &err), 0);
	CHECK(o.have_numeric);
	for (int i = 0; i < 4; i++)
		CHECK_MSG(fabs(o.numeric_rows[i].pct) < 1e-4, "%s %g %%", o.numeric_rows[i].label,
			  o.numeric_rows[i].pct);
	CHECK_NEAR(o.numeric_rows[0].a, o.r.apogee_m, 0);
	CHECK_NEAR(o.numeric_rows[0].b, o.nr.apogee_m, 0);
	/* Caporaso beside Gearhart: the rows are the two values and their ratio */
	CHECK_NEAR(o.caporaso_rows[3].a, o.cap.apogee, 0);
	CHECK_NEAR(o.caporaso_rows[3].b, o.r.apogee_m, 0);
	CHECK_REL(o.caporaso_rows[3].pct, (o.cap.apogee / o.r.apogee_m - 1) * 100, 1e-12);
	predict_run_free(&o);
	/* the real assumptions (mass falling, rho(h)) fly higher: the closed form is low */
	q.const_mass = q.const_rho = 0;
	CHECK_INT(predict_run(&q, &o, &err), 0);
	CHECK(o.numeric_rows[0].pct < 0);
	predict_run_free(&o);
}

TEST(cd_from_one_apogee_then_everything_for_it)
{
	struct predict_run_request q;
	struct predict_run_report o;
	struct ad_error err = TEST_ERROR;

	request(&q, 0);
	q.rho_kg_m3 = 1.008;	/* the article's rounded density: Cd 0.47954 */
	q.vehicle.cd = NAN;
	q.fit_cd = 1;
	q.fit_apogee_m = 3006.0;
	CHECK_INT(predict_run(&q, &o, &err), 0);
	CHECK_NEAR(o.fitted_cd, 0.47954, 5e-6);
	CHECK_NEAR(o.in.cd, o.fitted_cd, 0);
	CHECK_NEAR(o.r.apogee_m, 3006.0, 1e-7);
	predict_run_free(&o);
	/* above the vacuum apogee: no Cd */
	q.fit_apogee_m = 1e6;
	CHECK_INT(predict_run(&q, &o, &err), AD_ERR_NUMERIC);
	predict_run_free(&o);
}

TEST(cd_over_flights_at_their_own_sites)
{
	struct predict_run_request q;
	struct predict_run_report o;
	struct predict_flight fl[2];
	struct predict_run_flight a = { NAN, NAN, (100.0 - 32.0) * 5.0 / 9.0, 1220.0, 3006.0, NAN };
	struct predict_run_flight b = { 0.680 + 0.755, NAN, NAN, NAN, 3006.0, 1.0 };
	struct ad_error err = TEST_ERROR;

	request(&q, 0);
	/* a: its own 100 F, 1220 m by eq 19; b: the command's density, 1 % tracking */
	predict_run_flight_input(&q.motor, &q.vehicle, &a, 59.0, NAN, 1.1, AD_G0, &fl[0]);
	predict_run_flight_input(&q.motor, &q.vehicle, &b, 59.0, NAN, 1.1, AD_G0, &fl[1]);
	CHECK_REL(fl[0].in.rho_kg_m3, predict_density_eq19(100.0, 1220.0), 1e-12);
	CHECK_NEAR(fl[1].in.rho_kg_m3, 1.1, 0);
	CHECK_NEAR(fl[1].in.empty_mass_kg, 0.680, 1e-12);
	CHECK_NEAR(fl[1].sigma_m, 30.06, 1e-9);
	CHECK_NEAR(fl[0].sigma_m, 0, 0);
	/* without a command density, b's site is the standard day at sea level */
	predict_run_flight_input(&q.motor, &q.vehicle, &b, 59.0, NAN, NAN, AD_G0, &fl[1]);
	CHECK_NEAR(fl[1].in.rho_kg_m3, 1.225, 1e-12);
	q.vehicle.cd = NAN;
	q.fit_cd = 1;
	q.flights = fl;
	q.n_flights = 2;
	CHECK_INT(predict_run(&q, &o, &err), 0);
	/* each flight's own Cd, and the fit between them */
	CHECK_NEAR(o.flight_cd[0], 0.47954 * 1.008 / predict_density_eq19(100.0, 1220.0), 5e-6);
	CHECK(o.fitted_cd >= fmin(o.flight_cd[0], o.flight_cd[1]) - 1e-12);
	CHECK(o.fitted_cd <= fmax(o.flight_cd[0], o.flight_cd[1]) + 1e-12);
	CHECK_INT(o.fit.n, 2);
	predict_run_free(&o);
}

TEST(sweep_and_optimum)
{
	struct predict_run_request q;
	struct predict_run_report o;
	struct predict_input in;
	struct predict_result r;
	struct ad_error err = TEST_ERROR;

	request(&q, 0);
	q.sweep_from = 0.3;
	q.sweep_step = 0.1;
	q.sweep_n = 5;
	q.optimize_mass = 1;
	CHECK_INT(predict_run(&q, &o, &err), 0);
	CHECK_INT(o.n_sweep, 5);
	for (size_t i = 0; i < 5; i++) {
		predict_run_input(&q, &in);
		in.cd = 0.3 + 0.1 * (double)i;
		CHECK_INT(predict_closed_form(&in, &r, &err), 0);
		CHECK_NEAR(o.sweep[2 * i], in.cd, 1e-15);
		CHECK_REL(o.sweep[2 * i + 1], r.apogee_m, 1e-12);
		if (i)
			CHECK(o.sweep[2 * i + 1] < o.sweep[2 * i - 1]);
	}
	CHECK(isfinite(o.opt_mass_kg) && o.opt_apogee_m > o.r.apogee_m);
	predict_run_free(&o);
	/* reference/predictor.md, k fixed: the I65's optimum is a 0.0299 kg airframe, 3278.1 m */
	q.sweep_n = 0;
	q.vehicle.k_kg_per_m = 7.30e-4;
	CHECK_INT(predict_run(&q, &o, &err), 0);
	CHECK_NEAR(o.opt_mass_kg, 0.0299, 5e-5);
	CHECK_NEAR(o.opt_apogee_m, 3278.1, 0.05);
	CHECK_INT(o.opt_bound, 0);
	predict_run_free(&o);
}

TEST(stability_along_the_flight)
{
	/* DTV-1's K1, K2 (reference/dynamic-stability.md) on the Hypersonic's flight */
	double rho = 1.225, V = 15.0;
	struct predict_run_request q;
	struct predict_run_report o;
	struct predict_stability_vehicle sv = { 9.1e-4, 0.146 / (0.5 * rho * V * V),
						1.575e-3 / (0.5 * rho * V), 0 };
	struct predict_stability_point p;
	struct ad_error err = TEST_ERROR;

	request(&q, 0);
	q.vehicle.inertia_kgm2 = sv.inertia_kgm2;
	q.vehicle.k1_m3 = sv.k1_m3;
	q.vehicle.k2_m4 = sv.k2_m4;
	q.vehicle.guide_length_m = 1.5;
	CHECK_INT(predict_run(&q, &o, &err), 0);
	CHECK_INT(o.n_stab, 3);
	CHECK_STR(o.stab[0].where, "guide exit");
	CHECK_NEAR(o.stab[0].altitude_m, 1.5, 0);
	/* burnout: the closed form's speed, eq 19's density at that height */
	CHECK_INT(predict_stability_at(&sv, o.r.burnout_velocity_mps,
				       q.rho_kg_m3 * exp(-o.r.burnout_altitude_m / PREDICT_DENSITY_SCALE_M),
				       q.motor.prop_mass_kg / q.motor.burn_time_s, &p, &err), 0);
	CHECK_REL(o.stab[1].p.c1_nm_per_rad, p.c1_nm_per_rad, 1e-12);
	CHECK_REL(o.stab[1].p.damping_ratio, p.damping_ratio, 1e-12);
	/* no integrator: the peak speed is burnout's */
	CHECK_STR(o.stab[2].where, "peak speed");
	CHECK_NEAR(o.stab[2].p.speed_mps, o.stab[1].p.speed_mps, 0);
	predict_run_free(&o);
}
