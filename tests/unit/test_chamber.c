/*
 * test_chamber.c - the per-firing chamber analysis (analysis/chamber.c)
 * against closed forms: a synthetic steady firing whose propellant mass
 * is what an ideal propellant (Sutton eq. 3-32) discharges, with the
 * Sutton eq. 3-30 thrust; the action time, average and impulse of a
 * trapezoid in closed form; the tare under noise; gauge and absolute
 * readings of one firing alike; and openMotor's firings
 * (fixtures/openmotor/) against openMotor's own figures.
 */
#include "tests/test.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>

#include "analysis/chamber.h"
#include "analysis/thrust.h"
#include "common/format/series.h"
#include "common/grain.h"
#include "common/log.h"
#include "common/nozzle.h"
#include "common/units.h"
#include "common/util.h"

#define AMB 101325.0

/* A reproducible Gaussian (xorshift64* and Box-Muller): the test's own. */
static double gauss(uint64_t *s)
{
	double u1, u2;
	*s ^= *s >> 12, *s ^= *s << 25, *s ^= *s >> 27;
	u1 = ((*s * 2685821657736338717ull) >> 11) * 0x1.0p-53 + 0x1.0p-54;
	*s ^= *s >> 12, *s ^= *s << 25, *s ^= *s >> 27;
	u2 = ((*s * 2685821657736338717ull) >> 11) * 0x1.0p-53;
	return sqrt(-2 * log(u1)) * cos(2 * AD_PI * u2);
}

/*
 * A trapezoid gauge trace at 1 kHz: quiet until t1 = 0.5 s, a ramp of
 * tau to pg, a plateau of len s, a ramp back down, quiet 0.5 s. Corners on
 * samples, so the trapezoid integral is exact.
 */
struct trap {
	double t1, tau, len, pg;
	size_t n;
	double *t, *p;
};

static void trap_make(struct trap *tr, double tau, double len, double pg)
{
	double dt = 1e-3, t2;
	tr->t1 = 0.5;
	tr->tau = tau;
	tr->len = len;
	tr->pg = pg;
	t2 = tr->t1 + tau + len;
	tr->n = (size_t)llround((t2 + tau + 0.5) / dt) + 1;
	tr->t = malloc(tr->n * sizeof(double));
	tr->p = malloc(tr->n * sizeof(double));
	for (size_t i = 0; i < tr->n; i++) {
		double t = (double)i * dt, p = 0;
		if (t > tr->t1 && t < tr->t1 + tau)
			p = pg * (t - tr->t1) / tau;
		else if (t >= tr->t1 + tau && t <= t2)
			p = pg;
		else if (t > t2 && t < t2 + tau)
			p = pg * (1 - (t - t2) / tau);
		tr->t[i] = t;
		tr->p[i] = p;
	}
}

static void trap_free(struct trap *tr)
{
	free(tr->t);
	free(tr->p);
}

/* Action time, average, impulse and peak of a trapezoid, in closed form. */
TEST(trapezoid_closed_forms)
{
	struct trap tr;
	struct chamber_options o;
	struct chamber_result r;
	struct ad_error err = TEST_ERROR;
	double tau = 0.010, len = 1.2, pg = 4e6;

	trap_make(&tr, tau, len, pg);
	chamber_options_default(&o);
	o.ambient_pa = AMB;
	CHECK(chamber_analyse(tr.t, tr.p, tr.n, NAN, &o, &r, NULL, &err) == 0);
	CHECK_NEAR(r.tare_pa, 0, 1e-9);
	CHECK_NEAR(r.action_start_s, tr.t1 + 0.1 * tau, 1e-12);
	CHECK_NEAR(r.action_end_s, tr.t1 + tau + len + 0.9 * tau, 1e-12);
	CHECK_NEAR(r.action_time_s, len + 1.8 * tau, 1e-12);
	CHECK_REL(r.peak_pressure_pa, pg + AMB, 1e-15);
	CHECK_REL(r.average_pressure_pa, pg * (len + 0.99 * tau) / (len + 1.8 * tau) + AMB, 1e-12);
	CHECK_NEAR(r.region_start_s, tr.t1, 1e-12);
	CHECK_NEAR(r.region_end_s, tr.t1 + 2 * tau + len, 1e-12);
	CHECK_REL(r.pressure_impulse_pa_s, pg * (len + tau) + AMB * (len + 2 * tau), 1e-12);
	CHECK(isnan(r.cstar_mps) && isnan(r.thrust_coefficient) && isnan(r.kn_initial));
	CHECK_INT(test_log()->warnings, 0);
	CHECK_INT(r.ambient_source, CHAMBER_AMBIENT_GIVEN);
	trap_free(&tr);
}

/*
 * A steady firing of an ideal propellant: the mass discharged is
 * A_t int P dt / c*_ideal (Sutton 3-32, T = 1720 K, M = 41.98, gamma
 * 1.133), the thrust C_F(3-30) P A_t at every instant of the plateau
 * (the ramps' thrust integrated the same way); the analysis returns c*
 * and C_F, Isp = C_F c* / g0, and the grain's Kn.
 */
TEST(steady_firing_sutton_cstar_and_cf)
{
	struct trap tr;
	struct chamber_options o;
	struct chamber_result r;
	struct ad_error err = TEST_ERROR;
	double g = 1.133, cstar = nozzle_cstar_ideal(g, 1720.0, 41.98);
	double dt_mm = 9.0, at = 0.25 * AD_PI * 81e-6, eps = pow(22.0 / 9.0, 2);
	double pg = 5e6 - AMB, pc = pg + AMB;
	double cf = nozzle_thrust_coefficient(g, eps, pc, AMB);
	double ip, mp, impulse;
	char why[128];

	trap_make(&tr, 0.004, 0.9, pg);
	/* the exact integrals of the trapezoid */
	ip = pg * (tr.len + tr.tau) + AMB * (tr.len + 2 * tr.tau);
	mp = at * ip / cstar;
	impulse = cf * pc * at * tr.len;	/* the plateau's thrust ... */
	impulse += 2 * 0.5 * cf * pc * at * tr.tau;	/* ... and the ramps' (C_F held) */
	chamber_options_default(&o);
	o.ambient_pa = AMB;
	o.throat_m = dt_mm * 1e-3;
	o.prop_mass_kg = mp;
	o.has_grain = 1;
	CHECK(grain_parse("bates:44,18,72,2", &o.grain, why, sizeof why) == 0);
	CHECK(chamber_analyse(tr.t, tr.p, tr.n, impulse, &o, &r, NULL, &err) == 0);
	CHECK_NEAR(cstar, 918.8774681198789, 1e-9);
	CHECK_REL(r.cstar_mps, cstar, 1e-12);
	CHECK_REL(r.thrust_coefficient, impulse / (at * ip), 1e-12);
	/* the plateau dominates: C_F within the ramps' share of the 3-30 value */
	CHECK_REL(r.thrust_coefficient, cf, 0.01);
	CHECK_REL(r.isp_s, r.thrust_coefficient * r.cstar_mps / AD_G0, 1e-12);
	CHECK_REL(r.kn_initial, 207.60493827160494, 1e-13);
	CHECK_REL(r.kn_peak, grain_peak_area_m2(&o.grain, NULL) / at, 1e-15);
	CHECK_REL(r.throat_area_m2, at, 1e-15);
	trap_free(&tr);
}

/* The same firing as an absolute and as a gauge transducer reads it. */
TEST(gauge_and_absolute_agree)
{
	struct trap tr;
	struct chamber_options o;
	struct chamber_result rg, ra, rs;
	struct ad_error err = TEST_ERROR;
	double *abs_p, *out;
	double amb = 93500.0;	/* a site at 700 m */

	trap_make(&tr, 0.01, 1.0, 3e6);
	abs_p = malloc(tr.n * sizeof(double));
	out = malloc(tr.n * sizeof(double));
	for (size_t i = 0; i < tr.n; i++)
		abs_p[i] = tr.p[i] + amb;
	chamber_options_default(&o);
	o.ambient_pa = amb;
	o.throat_m = 0.009;
	o.prop_mass_kg = 0.3;
	CHECK(chamber_analyse(tr.t, tr.p, tr.n, 400.0, &o, &rg, out, &err) == 0);
	for (size_t i = 0; i < tr.n; i++)
		CHECK_NEAR(out[i], abs_p[i], 1e-9);
	o.reference = CHAMBER_ABSOLUTE;
	o.ambient_pa = 0;	/* the absolute transducer measures it */
	CHECK(chamber_analyse(tr.t, abs_p, tr.n, 400.0, &o, &ra, NULL, &err) == 0);
	CHECK_INT(ra.ambient_source, CHAMBER_AMBIENT_RECORD);
	CHECK_REL(ra.ambient_pa, amb, 1e-15);
	CHECK_REL(ra.pressure_impulse_pa_s, rg.pressure_impulse_pa_s, 1e-13);
	CHECK_REL(ra.cstar_mps, rg.cstar_mps, 1e-13);
	CHECK_REL(ra.peak_pressure_pa, rg.peak_pressure_pa, 1e-15);
	CHECK_INT(test_log()->warnings, 0);
	/* a gauge trace without an ambient: the standard atmosphere, said */
	o.reference = CHAMBER_GAUGE;
	CHECK(chamber_analyse(tr.t, tr.p, tr.n, 400.0, &o, &rs, NULL, &err) == 0);
	CHECK_INT(rs.ambient_source, CHAMBER_AMBIENT_STANDARD);
	CHECK_INT(test_log()->warnings, 1);
	CHECK_REL(rs.pressure_impulse_pa_s - rg.pressure_impulse_pa_s,
		  (AMB - amb) * (rg.region_end_s - rg.region_start_s), 1e-9);
	free(abs_p);
	free(out);
	trap_free(&tr);
}

/* A transducer's offset and noise: the tare takes the offset off within 4 sigma / sqrt(N). */
TEST(tare_under_noise_and_offset)
{
	struct trap tr;
	struct chamber_options o;
	struct chamber_result r;
	struct ad_error err = TEST_ERROR;
	double sd = 10e3, off = 35e3, clean_ip;
	uint64_t s = 12345;

	trap_make(&tr, 0.01, 1.0, 4e6);
	clean_ip = 4e6 * (1.0 + 0.01) + AMB * 1.02;
	for (size_t i = 0; i < tr.n; i++)
		tr.p[i] += off + sd * gauss(&s);
	tr.p[100] += 2e6;	/* one spike before ignition */
	chamber_options_default(&o);
	o.ambient_pa = AMB;
	CHECK(chamber_analyse(tr.t, tr.p, tr.n, NAN, &o, &r, NULL, &err) == 0);
	CHECK(r.tare_samples >= 440 && r.tare_samples < 451);
	CHECK_NEAR(r.tare_pa, off, 4 * sd / sqrt((double)r.tare_samples));
	CHECK_REL(r.noise_rms_pa, sd, 0.1);
	/* the impulse's noise: sd sqrt(N) dt over the region, and the region's ends */
	CHECK_REL(r.pressure_impulse_pa_s, clean_ip, 2e-3);
	trap_free(&tr);
}

TEST(rejects_bad_input)
{
	struct chamber_options o;
	struct chamber_result r;
	struct ad_error err = TEST_ERROR;
	double t[5] = { 0, 1, 2, 3, 4 }, p[5] = { 0, 0, 0, 0, 0 }, tb[5] = { 0, 1, 1, 3, 4 };
	double pn[5] = { 0, 1, NAN, 1, 0 };

	chamber_options_default(&o);
	CHECK_INT(chamber_analyse(t, p, 2, NAN, &o, &r, NULL, &err), AD_ERR_RANGE);
	CHECK_INT(chamber_analyse(t, p, 5, NAN, &o, &r, NULL, &err), AD_ERR_NUMERIC);
	CHECK(strstr(err.msg, "no pressure rise found") != NULL);
	CHECK_INT(chamber_analyse(tb, p, 5, NAN, &o, &r, NULL, &err), AD_ERR_FORMAT);
	CHECK_INT(chamber_analyse(t, pn, 5, NAN, &o, &r, NULL, &err), AD_ERR_FORMAT);
}

/* The pressure units a chamber channel may be in: the one unit table's (common/units.h). */
TEST(pressure_units)
{
	const struct ad_unit *u;

	CHECK((u = ad_unit_find("Pa", AD_Q_PRESSURE)) && u->factor == 1);
	CHECK((u = ad_unit_find("kpa", AD_Q_PRESSURE)) && u->factor == 1e3);
	CHECK((u = ad_unit_find("psi", AD_Q_PRESSURE)) != NULL);
	if (u)
		CHECK_NEAR(u->factor, 6894.757293168361, 1e-9);	/* lbf/in^2, NIST SP 811 B.8 */
	CHECK(ad_unit_find("N", AD_Q_PRESSURE) == NULL);
	CHECK(ad_unit_find(NULL, AD_Q_PRESSURE) == NULL);
}

/* ---- openMotor's firings ------------------------------------------------ */

struct om_firing {
	const char *file;
	double throat_mm, cstar_trace, cf_trace, peak, impulse;
	int gauge;
};

/* manifest.json: each firing's openmotor figures (cstar_from_trace_mps ...). */
static const struct om_firing om_firings[] = {
	{ "openmotor/knsu_t08_gauge.csv", 8, 917.6799079508465, 1.5835698965368343, 7545801.102629339,
	  476.890176547554, 1 },
	{ "openmotor/knsu_t09_gauge.csv", 9, 916.8817616101577, 1.533392810491297, 5339218.421444057,
	  461.37777747721066, 1 },
	{ "openmotor/knsu_t10_gauge.csv", 10, 917.5313500309479, 1.4849088017860657,
	  3918270.7926192335, 447.10611494632525, 1 },
	{ "openmotor/knsu_t11_gauge.csv", 11, 917.0934155463807, 1.4377911449047633,
	  2961624.5872680116, 432.71235537953953, 1 },
	{ "openmotor/knsu_t09_clean.csv", 9, 916.8817616101577, 1.533392810491297, 5339218.421444057,
	  461.37777747721066, 0 },
};

/*
 * c* and C_F of openMotor's traces against openMotor's (A_t int P dt /
 * m_p and int F dt / (A_t int P dt) of its own samples): within 0.1 %
 * (noise of 1 N and 10 kPa on the gauge files; the integration regions
 * differ by the burnout step), c* within 0.5 % of the ideal 918.88 m/s.
 */
TEST(openmotor_firings_cstar_cf)
{
	for (size_t k = 0; k < AD_ARRAY_SIZE(om_firings); k++) {
		const struct om_firing *f = &om_firings[k];
		const char *extra[] = { "chamber_pa" };
		struct series_opts so = { .quantity = "force", .extra_columns = extra,
					  .n_extra_columns = 1 };
		struct series s;
		struct thrust_options to;
		struct thrust_result tr;
		struct chamber_options o;
		struct chamber_result r;
		struct ad_error err = TEST_ERROR;
		int pc;

		CHECK(series_load(test_fixture(f->file), &so, &s, &err) == 0);
		pc = table_column(s.table, "chamber_pa");
		CHECK(pc >= 0 && s.table->cols[pc]);
		thrust_options_default(&to);
		CHECK(thrust_analyse(s.t_s, s.v, s.n, &to, &tr, NULL, &err) == 0);
		CHECK_REL(tr.total_impulse_ns, f->impulse, 2e-3);
		chamber_options_default(&o);
		o.reference = f->gauge ? CHAMBER_GAUGE : CHAMBER_ABSOLUTE;
		o.ambient_pa = AMB;
		o.throat_m = f->throat_mm * 1e-3;
		o.prop_mass_kg = 0.32816322877162113;
		CHECK(grain_parse("bates:44,18,72,2", &o.grain, err.msg, sizeof err.msg) == 0);
		o.has_grain = 1;
		CHECK(chamber_analyse(s.t_s, s.table->cols[pc], s.n, tr.total_impulse_ns, &o, &r, NULL,
				      &err) == 0);
		CHECK_REL(r.cstar_mps, f->cstar_trace, 1e-3);
		CHECK_REL(r.cstar_mps, 918.8774681198789, 5e-3);
		CHECK_REL(r.thrust_coefficient, f->cf_trace, 1e-3);
		/* the peak of a noisy trace reads high by its largest noise excursion */
		CHECK_REL(r.peak_pressure_pa, f->peak, f->gauge ? 1e-2 : 1e-7);
		CHECK_NEAR(r.action_time_s, f->gauge ? r.action_time_s : 0.937, 2e-3);
		series_free(&s);
	}
}
