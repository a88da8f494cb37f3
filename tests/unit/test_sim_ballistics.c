/*
 * test_sim_ballistics.c - the simulated stand's motor from its propellant
 * (daq/sim_ballistics.c through sim:stand): a simulated firing's c* and
 * C_F against their closed forms (c* as given: the nozzle passes all the
 * propellant; C_F as given, or Sutton eq. 3-30 with its pressure term),
 * the transducer's reference and ambient, the law a and n recovered from
 * three throats, and the options' refusals.
 */
#include "tests/test.h"

#include <math.h>
#include <stdlib.h>

#include "analysis/burnrate.h"
#include "analysis/chamber.h"
#include "analysis/thrust.h"
#include "common/grain.h"
#include "common/nozzle.h"
#include "common/util.h"
#include "daq/backend.h"
#include "daq/device.h"

/* The default stand: 2 mV/V, 10 V excitation, gain 250; this test's cell: 2224 N. */
#define V_PER_N (2e-3 * 10.0 / 2224.0 * 250.0)
/* The default transducer: 5 V over 1000 psi. */
#define V_PER_PA (5.0 / 6.894757e6)
#define RATE 5000.0
#define KNSU "a=1.00731e-4&n=0.319&rho=1800&cstar=918.88&grain=bates:44,18,72,2"

struct simdev {
	void *priv;
	double rate;
	struct daq_channel_info info[2];
};

static int sim_up(struct simdev *s, const char *rest)
{
	struct ad_error err = TEST_ERROR;
	struct daq_channel_req req[2] = { { "thrust", 0, 0, 0, DAQ_AREF_GROUND },
					  { "chamber", 0, 1, 0, DAQ_AREF_GROUND } };
	struct daq_stream_config cfg = { RATE, 2, req, 0, 0 };
	int rc;

	memset(s, 0, sizeof(*s));
	if ((rc = daq_sim_ops.open(rest, &s->priv, &err))) {
		printf("  open %s: %s\n", rest, err.msg);
		return rc;
	}
	rc = daq_sim_ops.configure(s->priv, &cfg, &s->rate, s->info, &err);
	if (!rc)
		rc = daq_sim_ops.start(s->priv, &err);
	return rc;
}

static void sim_down(struct simdev *s)
{
	daq_sim_ops.stop(s->priv);
	daq_sim_ops.close(s->priv);
}

/* A firing lit at 0.5 s, recorded for dur s: time, force (N) and gauge-or-absolute pressure (Pa). */
struct rec {
	size_t n;
	double *t, *f, *p;
};

static int record(const char *opts, double dur, struct rec *r)
{
	struct simdev s;
	char uri[512];
	uint32_t *buf;
	size_t got = 0;
	struct ad_error err = TEST_ERROR;

	snprintf(uri, sizeof(uri), "stand?%s&fire_at_s=0.5&igniter_delay_s=0&bits=24&capacity_n=2224&speed=max",
		 opts);
	if (sim_up(&s, uri))
		return -1;
	r->n = (size_t)(dur * RATE);
	buf = malloc(2 * r->n * sizeof(uint32_t));
	while (got < r->n) {
		long k = daq_sim_ops.read(s.priv, buf + 2 * got, r->n - got, 1000, &err);
		if (k <= 0)
			break;
		got += (size_t)k;
	}
	CHECK_INT(got, r->n);
	r->t = malloc(r->n * sizeof(double));
	r->f = malloc(r->n * sizeof(double));
	r->p = malloc(r->n * sizeof(double));
	for (size_t i = 0; i < r->n; i++) {
		r->t[i] = (double)i / s.rate;
		r->f[i] = daq_raw_to_range(&s.info[0].conv, buf[2 * i]) / V_PER_N;
		r->p[i] = daq_raw_to_range(&s.info[1].conv, buf[2 * i + 1]) / V_PER_PA;
	}
	free(buf);
	sim_down(&s);
	return 0;
}

static void rec_free(struct rec *r)
{
	free(r->t);
	free(r->f);
	free(r->p);
}

/* The firing's figures: thrust_analyse's total impulse, then the chamber analysis. */
static void analyse(const struct rec *r, double throat_mm, enum chamber_reference ref,
		    double ambient, struct chamber_result *ch)
{
	struct thrust_options to;
	struct thrust_result tr;
	struct chamber_options o;
	struct ad_error err = TEST_ERROR;

	thrust_options_default(&to);
	CHECK(thrust_analyse(r->t, r->f, r->n, &to, &tr, NULL, &err) == 0);
	chamber_options_default(&o);
	o.reference = ref;
	o.ambient_pa = ambient;
	o.throat_m = throat_mm * 1e-3;
	CHECK(grain_parse("bates:44,18,72,2", &o.grain, err.msg, sizeof err.msg) == 0);
	o.has_grain = 1;
	o.prop_mass_kg = 1800.0 * grain_volume_m3(&o.grain);
	CHECK(chamber_analyse(r->t, r->p, r->n, tr.total_impulse_ns, &o, ch, NULL, &err) == 0);
}

/*
 * c* = A_t int P dt / m_p is the given 918.88 m/s: the nozzle passes
 * P A_t / c* and the whole grain burns. Resolution: the burn's two edges,
 * each half a sample of the full pressure (0.01 % at 5 kHz and 1 s).
 * C_F given: int F dt / (A_t int P dt) is that number.
 */
TEST(cstar_and_given_cf_closed_forms)
{
	struct rec r;
	struct chamber_result ch;

	CHECK(record(KNSU "&throat_mm=9&cf=1.5", 2.0, &r) == 0);
	analyse(&r, 9, CHAMBER_GAUGE, NOZZLE_STD_ATMOSPHERE_PA, &ch);
	CHECK_REL(ch.cstar_mps, 918.88, 1.0 / (RATE * ch.action_time_s));
	CHECK_REL(ch.thrust_coefficient, 1.5, 1.0 / (RATE * ch.action_time_s));
	CHECK_REL(ch.kn_initial, 207.60493827160494, 1e-13);
	/* the burn time: the exact web time of the law (openMotor's 0.9389 s whole web) */
	CHECK_NEAR(ch.action_time_s, 0.9389, 2.0 / RATE);
	rec_free(&r);
}

/*
 * C_F from gamma and the area ratio (Sutton 3-30): at every instant
 * C_F = C_F,v - eps p3 / P with C_F,v = momentum + eps p2/p1, so over the
 * firing int F dt / (A_t int P dt) = C_F,v - eps p3 t_b / int P dt.
 */
TEST(sutton_cf_closed_form)
{
	struct rec r;
	struct chamber_result ch;
	double g = 1.133, eps = pow(22.0 / 9.0, 2), p3 = 90000.0;
	double pr = nozzle_exit_pressure_ratio(g, eps);
	double cfv = nozzle_thrust_coefficient(g, eps, 1e7, 0);	/* the vacuum one, any P */

	CHECK(record(KNSU "&throat_mm=9&gamma=1.133&exit_mm=22&amb_pa=90000", 2.0, &r) == 0);
	analyse(&r, 9, CHAMBER_GAUGE, p3, &ch);
	CHECK_REL(cfv, sqrt(2 * g * g / (g - 1) * pow(2 / (g + 1), (g + 1) / (g - 1)) *
			    (1 - pow(pr, (g - 1) / g))) + pr * eps, 1e-14);
	CHECK_REL(ch.cstar_mps, 918.88, 1.0 / (RATE * ch.action_time_s));
	CHECK_REL(ch.thrust_coefficient, cfv - eps * p3 * ch.action_time_s / ch.pressure_impulse_pa_s,
		  2.0 / (RATE * ch.action_time_s));
	rec_free(&r);
}

/* The transducer: gauge reads 0 before ignition, absolute the ambient; both give one firing. */
TEST(gauge_and_absolute_transducer)
{
	struct rec rg, ra;
	struct chamber_result cg, ca;

	CHECK(record(KNSU "&throat_mm=10&cf=1.4&amb_pa=95000", 1.8, &rg) == 0);
	CHECK(record(KNSU "&throat_mm=10&cf=1.4&amb_pa=95000&pref=absolute", 1.8, &ra) == 0);
	CHECK_NEAR(rg.p[100], 0, 1.0);
	CHECK_NEAR(ra.p[100], 95000, 1.0);
	analyse(&rg, 10, CHAMBER_GAUGE, 95000, &cg);
	analyse(&ra, 10, CHAMBER_ABSOLUTE, 0, &ca);
	CHECK_INT(ca.ambient_source, CHAMBER_AMBIENT_RECORD);
	CHECK_REL(ca.pressure_impulse_pa_s, cg.pressure_impulse_pa_s, 1e-6);
	CHECK_REL(ca.peak_pressure_pa, cg.peak_pressure_pa, 1e-6);
	rec_free(&rg);
	rec_free(&ra);
}

/*
 * The law from three throats of the simulator, with the transducer's
 * noise (20 kPa rms) and an offset: a and n within 0.002 and 0.5 % at
 * the mid pressure, and within two of their standard errors.
 */
TEST(law_from_three_throats)
{
	const double throats[] = { 8, 9.5, 11 };
	struct burnrate_firing f[3];
	struct rec r[3];
	struct chamber_result ch[3];
	double *pabs[3];
	struct burnrate_fit fit;
	struct ad_error err = TEST_ERROR;
	double a = 1.00731e-4, n = 0.319, rt;

	for (int k = 0; k < 3; k++) {
		char opts[256];
		struct chamber_options o;
		struct burnrate_input in = { 0 };
		snprintf(opts, sizeof opts, KNSU "&throat_mm=%g&cf=1.5&pc_noise_pa=2e4&pc_zero_v=0.01&seed=%d",
			 throats[k], k + 1);
		CHECK(record(opts, 2.2, &r[k]) == 0);
		chamber_options_default(&o);
		o.ambient_pa = NOZZLE_STD_ATMOSPHERE_PA;
		o.throat_m = throats[k] * 1e-3;
		CHECK(grain_parse("bates:44,18,72,2", &o.grain, err.msg, sizeof err.msg) == 0);
		o.prop_mass_kg = 1800.0 * grain_volume_m3(&o.grain);
		pabs[k] = malloc(r[k].n * sizeof(double));
		CHECK(chamber_analyse(r[k].t, r[k].p, r[k].n, NAN, &o, &ch[k], pabs[k], &err) == 0);
		/* the 0.01 V offset is 13.8 kPa: the tare takes it off */
		CHECK_NEAR(ch[k].tare_pa, 0.01 / V_PER_PA, 3e3);
		in = (struct burnrate_input){ .t_s = r[k].t, .p_abs_pa = pabs[k], .n = r[k].n,
					      .ch = &ch[k], .grain = o.grain, .throat_m = o.throat_m,
					      .prop_mass_kg = o.prop_mass_kg };
		CHECK(burnrate_firing_analyse(&in, &f[k], &err) == 0);
	}
	CHECK(burnrate_fit(f, 3, &fit, &err) == 0);
	rt = a * pow(fit.p_mid_pa, n);
	CHECK_NEAR(fit.n, n, 0.002);
	CHECK_REL(fit.r_mid_mps, rt, 5e-3);
	CHECK_MSG(fabs(fit.n - n) <= 2 * fit.n_stderr, "n %.5f +- %.5f", fit.n, fit.n_stderr);
	CHECK_MSG(fabs(fit.a - a) <= 2 * fit.a_stderr, "a %.6g +- %.3g", fit.a, fit.a_stderr);
	CHECK_MSG(fabs(fit.r_mid_mps - rt) <= 2 * fit.r_mid_stderr_mps, "r %.6g +- %.3g vs %.6g",
		  fit.r_mid_mps, fit.r_mid_stderr_mps, rt);
	if (getenv("AERODAQ_TEST_VERBOSE"))
		printf("  sim law: n %.5f +- %.5f, a %.6g +- %.3g, r_mid %.6g (%+.3f %%) at %.4g Pa, %s\n",
		       fit.n, fit.n_stderr, fit.a, fit.a_stderr, fit.r_mid_mps,
		       100 * (fit.r_mid_mps / rt - 1), fit.p_mid_pa, fit.stderr_method);
	for (int k = 0; k < 3; k++) {
		burnrate_firing_free(&f[k]);
		free(pabs[k]);
		rec_free(&r[k]);
	}
}

TEST(propellant_options_refused)
{
	static const struct { const char *uri, *want; } bad[] = {
		{ "stand?a=1e-4&n=0.3&rho=1800&cstar=900&grain=bates:44,18,72,2&cf=1.5",
		  "needs option 'throat_mm'" },
		{ "stand?" KNSU "&throat_mm=9", "either cf" },
		{ "stand?" KNSU "&throat_mm=9&cf=1.5&exit_mm=22&gamma=1.2", "either cf" },
		{ "stand?" KNSU "&throat_mm=9&exit_mm=5&gamma=1.2", "exit_mm 5 is smaller" },
		{ "stand?" KNSU "&throat_mm=9&cf=1.5&motor=x.eng", "exclude each other" },
		{ "stand?a=1e-4&n=0.3&rho=1800&cstar=900&grain=bates:44,18&throat_mm=9&cf=1.5",
		  "option 'grain': expected bates:" },
		{ "stand?" KNSU "&throat_mm=40&cf=1.5", "not above the ambient" },
		{ "stand?" KNSU "&throat_mm=9&cf=1.5&pref=sealed", "pref" },
		{ "stand?a=1e-4&n=1.5&rho=1800&cstar=900&grain=bates:44,18,72,2&throat_mm=9&cf=1.5",
		  "option 'n'" },
	};

	for (size_t i = 0; i < AD_ARRAY_SIZE(bad); i++) {
		struct ad_error err = TEST_ERROR;
		void *priv = NULL;
		CHECK_MSG(daq_sim_ops.open(bad[i].uri, &priv, &err) == AD_ERR_ARG, "accepted %s", bad[i].uri);
		CHECK_MSG(strstr(err.msg, bad[i].want) != NULL, "'%s' lacks '%s'", err.msg, bad[i].want);
		if (priv)
			daq_sim_ops.close(priv);
	}
}
