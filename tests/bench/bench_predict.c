/*
 * bench_predict.c - speed of the predictor (issue 6): closed-form
 * predictions per second against a bare loop of the same length in the
 * same run (best of 20, CPU time), the time of one Cd fit (Brent root of eq 17 in Cd), and of
 * one --numeric flight (rk8pd) with the AeroTech I65W curve and with
 * constant thrust. Targets: >= 10 M predictions/s, a fit <= 20 us, a
 * numeric flight <= 5 ms. Prints the figures for docs/predict.md; exits
 * 1 when a target is missed.
 */
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "common/format/motor.h"
#include "analysis/predict.h"
#include "common/util.h"

/*
 * CPU time of this process: the build machine is shared by several jobs,
 * and wall time would count the time others run on our core.
 */
static double cpu_s(void)
{
	struct timespec ts;

	clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
	return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void hypersonic_i65(struct predict_input *in)
{
	predict_input_init(in);
	in->thrust_n = 65.0;
	in->burn_time_s = 10.8;
	in->motor_mass_kg = 0.755;
	in->prop_mass_kg = 0.378;
	in->empty_mass_kg = 0.680;
	in->diameter_m = 0.0620;
	in->cd = 0.48;
	in->rho_kg_m3 = predict_density_eq19(100.0, 1220.0);
}

int main(void)
{
	enum { N_CF = 1000000, N_FIT = 20000, N_NUM = 200 };
	struct predict_input in;
	struct predict_result r;
	struct ad_error err = AD_ERROR_INIT(NULL);
	volatile double sink = 0.0;
	double t0, t_base, t_cf, t_fit, t_num_curve, t_num_const, acc = 0.0;
	int fail = 0;

	hypersonic_i65(&in);

	/*
	 * Best of 20 repetitions in CPU time (the machine is shared): the
	 * baseline is the same loop with the same varying input and no
	 * prediction.
	 */
	t_base = t_cf = 1e9;
	for (int rep = 0; rep < 20; rep++) {
		double tb, tc;

		acc = 0.0;
		t0 = cpu_s();
		for (int i = 0; i < N_CF; i++) {
			in.cd = 0.3 + (i & 1023) * 1e-4;
			acc += in.cd;
		}
		tb = cpu_s() - t0;
		sink = acc;
		acc = 0.0;
		t0 = cpu_s();
		for (int i = 0; i < N_CF; i++) {
			in.cd = 0.3 + (i & 1023) * 1e-4;
			predict_closed_form(&in, &r, &err);
			acc += r.apogee_m;
		}
		tc = cpu_s() - t0;
		sink = acc;
		t_base = tb < t_base ? tb : t_base;
		t_cf = tc < t_cf ? tc : t_cf;
	}

	acc = 0.0;
	in.cd = 0.48;
	t0 = cpu_s();
	for (int i = 0; i < N_FIT; i++) {
		double cd;
		if (predict_fit_cd(&in, 2900.0 + (i & 255), &cd, &err))
			return 1;
		acc += cd;
	}
	t_fit = (cpu_s() - t0) / N_FIT;
	sink = acc;

	{
		struct motor_curve c;
		struct predict_numeric_options o;
		struct predict_numeric_result n;
		const char *top = getenv("AERODAQ_SRCDIR");
		char path[4096];

		snprintf(path, sizeof(path), "%s/fixtures/motors/AeroTech_I65W.eng", top ? top : ".");
		motor_curve_init(&c);
		if (motor_read_eng(path, 0, &c, NULL, &err)) {
			fprintf(stderr, "bench_predict: %s\n", err.msg);
			return 1;
		}
		predict_numeric_options_init(&o);
		o.curve_t_s = c.t_s;
		o.curve_f_n = c.f_n;
		o.curve_n = c.n;
		t0 = cpu_s();
		for (int i = 0; i < N_NUM; i++) {
			if (predict_numeric(&in, &o, &n, &err))
				return 1;
			sink = n.apogee_m;
		}
		t_num_curve = (cpu_s() - t0) / N_NUM;
		o.thrust_model = PREDICT_THRUST_CONSTANT;
		t0 = cpu_s();
		for (int i = 0; i < N_NUM; i++) {
			if (predict_numeric(&in, &o, &n, &err))
				return 1;
			sink = n.apogee_m;
		}
		t_num_const = (cpu_s() - t0) / N_NUM;
		motor_curve_free(&c);
	}
	(void)sink;

	{
		double rate = N_CF / t_cf, base = N_CF / t_base;
		printf("bench_predict: closed form %.1f M predictions/s (%.1f ns each; bare loop "
		       "%.0f M/s: one prediction = %.0f bare iterations) [target >= 10 M/s]\n",
		       rate / 1e6, t_cf / N_CF * 1e9, base / 1e6, base / rate);
		printf("bench_predict: Cd fit %.2f us [target <= 20 us]\n", t_fit * 1e6);
		printf("bench_predict: --numeric %.3f ms per flight with the I65W curve, %.3f ms "
		       "with constant thrust [target <= 5 ms]\n", t_num_curve * 1e3, t_num_const * 1e3);
		fail = rate < 10e6 || t_fit > 20e-6 || t_num_curve > 5e-3 || t_num_const > 5e-3;
	}
	if (fail)
		printf("bench_predict: FAIL (a target was missed)\n");
	return fail;
}
