/*
 * test_burnrate.c - the burn-rate law (analysis/burnrate.c) recovered
 * from firings of a known propellant: closed-form traces of the
 * quasi-steady chamber (every instant exact), and openMotor 0.5's own
 * firings of KNSU through four throats (fixtures/openmotor/, a =
 * 1.0073115141607291e-4 m/(s Pa^n), n = 0.319, gauge pressure with 10 kPa
 * of noise). The tolerances: n within 0.003 (a gauge pressure taken for
 * absolute moves it by 0.007, tested to fail), r at the mid pressure
 * within 1 % (a within 3 % there), the truth within two of the stated
 * standard errors.
 */
#include "tests/test.h"

#include <math.h>
#include <stdlib.h>

#include "analysis/burnrate.h"
#include "analysis/chamber.h"
#include "common/format/series.h"
#include "common/grain.h"
#include "common/nozzle.h"
#include "common/util.h"

#define KNSU_A 1.0073115141607291e-4
#define KNSU_N 0.319
#define FX_MASS 0.32816322877162113
#define AMB 101325.0

/* A firing read, analysed and inverted; the arrays it owns. */
struct firing {
	struct series s;
	double *p_abs;
	struct chamber_result ch;
	struct burnrate_firing f;
};

static int fire_fixture(const char *file, double throat_mm, enum chamber_reference ref,
			double ambient, struct firing *fr)
{
	const char *extra[] = { "chamber_pa" };
	struct series_opts so = { .quantity = "force", .extra_columns = extra, .n_extra_columns = 1 };
	struct chamber_options o;
	struct burnrate_input in = { 0 };
	struct ad_error err = TEST_ERROR;
	int pc;

	memset(fr, 0, sizeof(*fr));
	CHECK(series_load(test_fixture(file), &so, &fr->s, &err) == 0);
	pc = table_column(fr->s.table, "chamber_pa");
	chamber_options_default(&o);
	o.reference = ref;
	o.ambient_pa = ambient;
	o.throat_m = throat_mm * 1e-3;
	o.prop_mass_kg = FX_MASS;
	fr->p_abs = malloc(fr->s.n * sizeof(double));
	if (chamber_analyse(fr->s.t_s, fr->s.table->cols[pc], fr->s.n, NAN, &o, &fr->ch, fr->p_abs,
			    &err) != 0)
		return -1;
	in.t_s = fr->s.t_s;
	in.p_abs_pa = fr->p_abs;
	in.n = fr->s.n;
	in.ch = &fr->ch;
	CHECK(grain_parse("bates:44,18,72,2", &in.grain, err.msg, sizeof err.msg) == 0);
	in.throat_m = o.throat_m;
	in.prop_mass_kg = FX_MASS;
	return burnrate_firing_analyse(&in, &fr->f, &err);
}

static void firing_free(struct firing *fr)
{
	burnrate_firing_free(&fr->f);
	free(fr->p_abs);
	series_free(&fr->s);
}

static const struct { const char *file; double throat_mm; } fx[] = {
	{ "openmotor/knsu_t08_gauge.csv", 8 }, { "openmotor/knsu_t09_gauge.csv", 9 },
	{ "openmotor/knsu_t10_gauge.csv", 10 }, { "openmotor/knsu_t11_gauge.csv", 11 },
};

static int fit_fixtures(enum chamber_reference ref, double ambient, struct burnrate_fit *fit)
{
	struct firing fr[4];
	struct burnrate_firing f[4];
	struct ad_error err = TEST_ERROR;
	int rc = 0;

	for (size_t k = 0; k < 4; k++) {
		CHECK(fire_fixture(fx[k].file, fx[k].throat_mm, ref, ambient, &fr[k]) == 0);
		f[k] = fr[k].f;
	}
	rc = burnrate_fit(f, 4, fit, &err);
	for (size_t k = 0; k < 4; k++)
		firing_free(&fr[k]);
	return rc;
}

TEST(openmotor_knsu_law_recovered)
{
	struct burnrate_fit fit;
	double r_true;

	CHECK(fit_fixtures(CHAMBER_GAUGE, AMB, &fit) == 0);
	r_true = KNSU_A * pow(fit.p_mid_pa, KNSU_N);
	CHECK(fit.points > 3900 && fit.points <= 3939);	/* 3939 samples above half the peak */
	CHECK_INT(fit.firings, 4);
	CHECK_NEAR(fit.n, KNSU_N, 0.003);
	CHECK_REL(fit.r_mid_mps, r_true, 0.01);
	CHECK_REL(fit.a * pow(fit.p_mid_pa, KNSU_N), r_true, 0.03);
	CHECK_MSG(fabs(fit.n - KNSU_N) <= 2 * fit.n_stderr, "n %.5f +- %.5f vs %.3f", fit.n,
		  fit.n_stderr, KNSU_N);
	CHECK_MSG(fabs(fit.a - KNSU_A) <= 2 * fit.a_stderr, "a %.6g +- %.3g vs %.6g", fit.a,
		  fit.a_stderr, KNSU_A);
	/*
	 * Not r_mid within its standard error: openMotor leaves a sliver of
	 * 2.54e-5 m of web unburnt that its propellant mass counts, so every
	 * firing's c* is ~0.2 % low and every r as much high, alike (+0.14 %
	 * here): a bias common to all firings that no fit can see.
	 */
	CHECK(fit.r_mid_mps > r_true && fit.r_mid_mps < r_true * 1.003);
	/* the points' own scatter would claim n to 1e-4; the ends' resolution says more */
	CHECK(fit.n_stderr > 3e-4 && fit.n_stderr < 2e-3);
	CHECK_STR(fit.stderr_method, "serial+ends");
	CHECK(fit.p_lo_pa > 2.4e6 && fit.p_hi_pa < 7.6e6);
	/* the single points fitted alike */
	CHECK_NEAR(fit.sp_n, KNSU_N, 0.003);
}

/* A gauge trace taken for absolute (no ambient added) moves n beyond the tolerance above. */
TEST(openmotor_gauge_taken_for_absolute_is_caught)
{
	struct burnrate_fit fit;

	/* "absolute" with the pre-ignition level (about 0 Pa) as the ambient */
	CHECK(fit_fixtures(CHAMBER_ABSOLUTE, 0, &fit) == 0);
	CHECK_MSG(fabs(fit.n - KNSU_N) > 0.005, "n %.5f: the mistake went unseen", fit.n);
	CHECK_MSG(fabs(fit.n - KNSU_N) > 5 * fit.n_stderr, "n %.5f +- %.5f", fit.n, fit.n_stderr);
}

/* Nakka's single point of each firing: web / web time at the mean pressure, within 0.5 % of the law. */
TEST(openmotor_single_points)
{
	for (size_t k = 0; k < 4; k++) {
		struct firing fr;
		CHECK(fire_fixture(fx[k].file, fx[k].throat_mm, CHAMBER_GAUGE, AMB, &fr) == 0);
		CHECK_NEAR(fr.f.web_m, 0.013, 1e-15);
		CHECK_REL(fr.f.sp_burn_rate_mps, KNSU_A * pow(fr.f.sp_pressure_pa, KNSU_N), 5e-3);
		/* the knee: openMotor's burnout instant (the last sample of full pressure) */
		CHECK_NEAR(fr.f.sp_knee_s, 0.2 + fr.ch.action_time_s - 0.001, 2e-3);
		CHECK_REL(fr.f.cstar_mps, 918.8774681198789, 3e-3);
		CHECK_NEAR(fr.f.burnt_fraction, 1.0, 1e-12);
		firing_free(&fr);
	}
}

/*
 * The exact quasi-steady chamber of a BATES grain (the ODE dx/dt = a P^n
 * with P = (Kn(x) a rho c*)^(1/(1-n)) solved by quadrature of dt = dx /
 * (a P(x)^n)), sampled at 2 kHz: the method recovers a and n to the
 * sampling's resolution at three throats, for a progressive and a
 * regressive grain.
 */
struct exact {
	size_t n;
	double *t, *p;
	double mass;
};

static void exact_firing(const struct grain_bates *g, double throat_m, double a, double n,
			 double rho, double cstar, double rate, struct exact *e)
{
	double at = chamber_throat_area_m2(throat_m), xb = grain_burnout_m(g);
	size_t steps = 200000, cap = 0;
	double tb = 0, pre = 0.25, post = 0.25;
	double *xt = malloc((steps + 1) * sizeof(double)), *tt = malloc((steps + 1) * sizeof(double));

	/* t(x) by Simpson's rule on [x_k, x_k+1] */
	tt[0] = 0;
	xt[0] = 0;
	for (size_t k = 0; k < steps; k++) {
		double x0 = xb * k / steps, x1 = xb * (k + 1) / steps, xm = 0.5 * (x0 + x1), f[3];
		double xs[3] = { x0, xm, x1 };
		for (int j = 0; j < 3; j++) {
			double ab = grain_burn_area_m2(g, fmin(xs[j], xb * (1 - 1e-12)));
			double p = nozzle_equilibrium_pressure(ab / at, a, n, rho, cstar);
			f[j] = 1.0 / (a * pow(p, n));
		}
		xt[k + 1] = x1;
		tt[k + 1] = tt[k] + (x1 - x0) / 6.0 * (f[0] + 4 * f[1] + f[2]);
	}
	tb = tt[steps];
	e->n = (size_t)((pre + tb + post) * rate) + 1;
	e->t = malloc(e->n * sizeof(double));
	e->p = malloc(e->n * sizeof(double));
	for (size_t i = 0, k = 0; i < e->n; i++) {
		double t = i / rate - pre, p = 0;	/* gauge */
		if (t >= 0 && t < tb) {
			while (k < steps && tt[k + 1] <= t)
				k++;
			double x = xt[k] + (xt[k + 1] - xt[k]) * (t - tt[k]) / (tt[k + 1] - tt[k]);
			double ab = grain_burn_area_m2(g, x);
			p = nozzle_equilibrium_pressure(ab / at, a, n, rho, cstar) - AMB;
		}
		e->t[i] = i / rate;
		e->p[i] = p;
	}
	(void)cap;
	e->mass = rho * grain_volume_m3(g);
	free(xt);
	free(tt);
}

static void exact_law(const char *spec, const double *throats_mm, double a, double n)
{
	struct grain_bates g;
	struct burnrate_firing f[3];
	struct exact e[3];
	struct chamber_result ch[3];
	struct burnrate_fit fit;
	struct ad_error err = TEST_ERROR;
	double rho = 1800, cstar = 918.88, r_true;
	double *pabs[3];

	CHECK(grain_parse(spec, &g, err.msg, sizeof err.msg) == 0);
	for (int k = 0; k < 3; k++) {
		struct chamber_options o;
		struct burnrate_input in = { 0 };
		exact_firing(&g, throats_mm[k] * 1e-3, a, n, rho, cstar, 2000, &e[k]);
		chamber_options_default(&o);
		o.ambient_pa = AMB;
		o.throat_m = throats_mm[k] * 1e-3;
		o.prop_mass_kg = e[k].mass;
		pabs[k] = malloc(e[k].n * sizeof(double));
		CHECK(chamber_analyse(e[k].t, e[k].p, e[k].n, NAN, &o, &ch[k], pabs[k], &err) == 0);
		/* c* to the resolution of the burn's two edges, half a sample each */
		CHECK_REL(ch[k].cstar_mps, cstar, 1.0 / (2000 * ch[k].action_time_s));
		in.t_s = e[k].t;
		in.p_abs_pa = pabs[k];
		in.n = e[k].n;
		in.ch = &ch[k];
		in.grain = g;
		in.throat_m = o.throat_m;
		in.prop_mass_kg = e[k].mass;
		CHECK(burnrate_firing_analyse(&in, &f[k], &err) == 0);
	}
	CHECK(burnrate_fit(f, 3, &fit, &err) == 0);
	r_true = a * pow(fit.p_mid_pa, n);
	CHECK_NEAR(fit.n, n, 1e-3);
	CHECK_REL(fit.r_mid_mps, r_true, 1e-3);
	CHECK_MSG(fabs(fit.n - n) <= 2 * fit.n_stderr, "%s: n %.6f +- %.6f vs %.4f", spec, fit.n,
		  fit.n_stderr, n);
	CHECK_MSG(fabs(fit.a - a) <= 2 * fit.a_stderr, "%s: a %.6g +- %.3g vs %.6g", spec, fit.a,
		  fit.a_stderr, a);
	for (int k = 0; k < 3; k++) {
		burnrate_firing_free(&f[k]);
		free(pabs[k]);
		free(e[k].t);
		free(e[k].p);
	}
}

TEST(exact_chamber_law_recovered)
{
	const double t1[] = { 8, 9.5, 11 }, t2[] = { 10, 12, 14 };

	exact_law("bates:44,18,72,2", t1, KNSU_A, KNSU_N);	/* progressive */
	exact_law("bates:54,30,40,3", t2, 3.517054143255937e-05, 0.3273);	/* regressive */
}

TEST(fit_refuses_one_pressure)
{
	struct burnrate_firing f = { 0 };
	struct burnrate_fit fit;
	struct ad_error err = TEST_ERROR;
	double p[4] = { 5e6, 5e6, 5e6, 5e6 }, r[4] = { 0.01, 0.011, 0.012, 0.01 };

	f.n_points = 4;
	f.p_pa = p;
	f.r_mps = r;
	f.p_min_pa = f.p_max_pa = 5e6;
	CHECK_INT(burnrate_fit(&f, 1, &fit, &err), AD_ERR_NUMERIC);
	CHECK(strstr(err.msg, "one pressure") != NULL);
	f.n_points = 2;
	CHECK_INT(burnrate_fit(&f, 1, &fit, &err), AD_ERR_NUMERIC);
}

TEST(knee_of_a_plateau)
{
	double t[200], p[200];

	for (int i = 0; i < 200; i++) {
		t[i] = i * 0.01;
		/* a slow rise to 1.2, then a tail-off of 0.3 s from t = 1.5 */
		p[i] = t[i] < 1.5 ? 1.0 + 0.2 * t[i] / 1.5 : fmax(1.2 * (1 - (t[i] - 1.5) / 0.3), 0);
	}
	CHECK_NEAR(burnrate_knee_s(t, p, 200, 0.3, 1.77), 1.5, 1e-9);
	CHECK_NEAR(burnrate_knee_s(t, p, 200, 1.0, 1.0), 1.0, 0);
}
