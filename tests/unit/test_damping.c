/*
 * Unit tests of analysis/damping.c on synthetic balance records whose
 * answer is known in closed form: releases of a model with chosen I_L,
 * C1 and C2 (C1 = I w_n^2, C2 = 2 I D, zeta = D / w_n), a tare record of
 * a known spring, the ideal-gas density and pitot airspeed, a raw count
 * at the converter's end, and the refusals.
 */
#include "tests/test.h"

#include <stdint.h>
#include <stdlib.h>

#include "analysis/damping.h"
#include "common/err.h"
#include "common/util.h"

#define DEG (AD_PI / 180.0)
#define FS 200.0
#define CYCLE 2400	/* samples per release: 1 s ramp, 2 s hold, 9 s decay */

static uint64_t rng_state;

static double grand(void)
{
	/* splitmix64 -> Box-Muller */
	double u[2];
	for (int k = 0; k < 2; k++) {
		uint64_t z = (rng_state += 0x9e3779b97f4a7c15ull);
		z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
		z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
		z ^= z >> 31;
		u[k] = ((double)(z >> 11) + 0.5) / 9007199254740992.0;
	}
	return sqrt(-2.0 * log(u[0])) * cos(2.0 * AD_PI * u[1]);
}

struct synth {
	double t[3 * CYCLE], x[3 * CYCLE];
	size_t n;
};

/*
 * Three releases from +-th of a model with natural frequency wn and
 * damping rate D: held, let go at rest, th e^{-Dt}(cos wd t + D/wd sin wd t).
 */
static void make_record(struct synth *s, double th, double wn, double D, double sigma)
{
	double wd = sqrt(wn * wn - D * D);

	s->n = 3 * CYCLE;
	for (int c = 0; c < 3; c++) {
		size_t base = (size_t)c * CYCLE;
		double sgn = c == 1 ? -1 : 1;
		for (size_t i = 0; i < 200; i++)
			s->x[base + i] = sgn * th * (double)i / 200.0;
		for (size_t i = 200; i < 600; i++)
			s->x[base + i] = sgn * th;
		for (size_t i = 600; i < CYCLE; i++) {
			double t = (double)(i - 599) / FS;
			s->x[base + i] = sgn * th * exp(-D * t) * (cos(wd * t) + D / wd * sin(wd * t));
		}
	}
	for (size_t i = 0; i < s->n; i++) {
		s->t[i] = (double)i / FS;
		s->x[i] += sigma * grand();
	}
}

static void options(struct damping_options *o, double inertia)
{
	memset(o, 0, sizeof(*o));
	o->inertia_kgm2 = inertia;
	o->airspeed_mps = -1;
	o->pressure_pa = DAMPING_ISA_PRESSURE_PA;
}

static struct synth rec_a, rec_b;

TEST(three_releases_give_c1_c2_zeta)
{
	/* I_L 1e-3 kg m^2, w_n 12 rad/s, zeta 0.05: C1 = 0.144 N m/rad, C2 = 1.2e-3 */
	double I = 1e-3, wn = 12, zeta = 0.05, D = zeta * wn;
	struct damping_record r;
	struct damping_options o;
	struct damping_report rep;
	struct ad_error err = TEST_ERROR;

	rng_state = 3;
	make_record(&rec_a, 10 * DEG, wn, D, 0.01 * DEG);
	options(&o, I);
	CHECK_INT(damping_record_init(&r, "synthetic", rec_a.t, rec_a.x, rec_a.n, &err), 0);
	CHECK_NEAR(r.rate_hz, FS, 1e-9);
	CHECK_INT(damping_find_releases(&r, DAMPING_DEFAULT_THRESHOLD_DEG, 0, &err), 0);
	CHECK_INT(r.n_rel, 3);
	CHECK_INT(damping_analyse(&r, NULL, &o, NULL, NULL, &rep, &err), 0);
	CHECK_INT(rep.n_ok, 3);
	CHECK_REL(rep.summary.natural_freq_hz, wn / (2 * AD_PI), 1e-4);
	CHECK_REL(rep.summary.damping_per_s, D, 5e-3);
	CHECK_REL(rep.summary.zeta, zeta, 5e-3);
	CHECK_REL(rep.summary.c1, I * wn * wn, 2e-4);
	CHECK_REL(rep.summary.c2, 2 * I * D, 5e-3);
	CHECK(rep.summary.zeta_stderr > 0 && rep.summary.zeta_stderr < 1e-3);
	CHECK_INT(rep.band, OSCILL_UNDERDAMPED);
	CHECK(rep.has_responses);
	/* no airspeed, no pitot: no K1, K2 */
	CHECK(isnan(rep.summary.k1) && isnan(rep.summary.airspeed_mps));
	for (size_t k = 0; k < 3; k++)
		CHECK_NEAR(fabs(rep.releases[k].hold_angle_deg), 10, 0.05);
	/* without I_L: the frequencies and zeta, no C1 */
	damping_report_free(&rep);
	options(&o, 0);
	CHECK_INT(damping_analyse(&r, NULL, &o, NULL, NULL, &rep, &err), 0);
	CHECK(isnan(rep.summary.c1) && isnan(rep.summary.c2));
	CHECK_REL(rep.summary.zeta, zeta, 5e-3);
	CHECK_INT(rep.band, OSCILL_UNDERDAMPED);
	damping_report_free(&rep);
	damping_record_free(&r);
}

TEST(air_from_pitot_and_temperature)
{
	/* q 135 Pa at 20 degC, 101325 Pa: rho = p / (R T), V = sqrt(2 q / rho) */
	double I = 1e-3, wn = 12, D = 0.6, q = 135, Tc = 20;
	double rho = DAMPING_ISA_PRESSURE_PA / (DAMPING_R_AIR_J_KGK * (Tc + 273.15));
	double V = sqrt(2 * q / rho);
	static double pitot[3 * CYCLE], temp[3 * CYCLE];
	struct damping_air air = { pitot, temp, 0 };
	struct damping_record r;
	struct damping_options o;
	struct damping_report rep;
	struct ad_error err = TEST_ERROR;

	rng_state = 5;
	make_record(&rec_a, 10 * DEG, wn, D, 0.005 * DEG);
	for (size_t i = 0; i < rec_a.n; i++) {
		pitot[i] = q;
		temp[i] = Tc;
	}
	options(&o, I);
	CHECK_INT(damping_record_init(&r, "air", rec_a.t, rec_a.x, rec_a.n, &err), 0);
	CHECK_INT(damping_find_releases(&r, 3, 0, &err), 0);
	CHECK_INT(damping_analyse(&r, &air, &o, NULL, NULL, &rep, &err), 0);
	CHECK_REL(rep.summary.rho_kg_m3, rho, 1e-12);
	CHECK_REL(rep.summary.airspeed_mps, V, 1e-12);
	CHECK_REL(rep.summary.k1, rep.summary.c1 / (0.5 * rho * V * V), 1e-9);
	CHECK_REL(rep.summary.k2, rep.summary.c2 / (0.5 * rho * V), 1e-9);
	damping_report_free(&rep);
	/* the same temperature in kelvin */
	for (size_t i = 0; i < rec_a.n; i++)
		temp[i] = Tc + 273.15;
	air.temperature_kelvin = 1;
	CHECK_INT(damping_analyse(&r, &air, &o, NULL, NULL, &rep, &err), 0);
	CHECK_REL(rep.summary.rho_kg_m3, rho, 1e-12);
	damping_report_free(&rep);
	damping_record_free(&r);
}

TEST(tare_subtracts_the_spring)
{
	/*
	 * Wind on: spring plus air, w_n^2 = (k_s + k_a) / I, D = D_s + D_a;
	 * wind off: the spring alone. What remains is the air's.
	 */
	double I = 1e-3, ks = 0.05, ka = 0.094, Ds = 0.1, Da = 0.5;
	struct damping_record on, off;
	struct damping_options o;
	struct damping_tare tare;
	struct damping_report rep;
	struct ad_error err = TEST_ERROR;

	rng_state = 7;
	make_record(&rec_a, 10 * DEG, sqrt((ks + ka) / I), Ds + Da, 0.005 * DEG);
	make_record(&rec_b, 10 * DEG, sqrt(ks / I), Ds, 0.005 * DEG);
	options(&o, I);
	CHECK_INT(damping_record_init(&off, "tare", rec_b.t, rec_b.x, rec_b.n, &err), 0);
	CHECK_INT(damping_find_releases(&off, 3, 0, &err), 0);
	CHECK_INT(damping_tare_of(&off, &o, &tare, &err), 0);
	CHECK_INT(tare.n_releases, 3);
	CHECK_REL(tare.omega_n2, ks / I, 1e-3);
	CHECK_REL(tare.damping_per_s, Ds, 2e-2);
	CHECK_INT(damping_record_init(&on, "run", rec_a.t, rec_a.x, rec_a.n, &err), 0);
	CHECK_INT(damping_find_releases(&on, 3, 0, &err), 0);
	CHECK_INT(damping_analyse(&on, NULL, &o, &tare, NULL, &rep, &err), 0);
	CHECK_REL(rep.summary.c1, ka, 2e-3);
	CHECK_REL(rep.summary.damping_per_s, Da, 1e-2);
	CHECK_REL(rep.summary.c2, 2 * I * Da, 1e-2);
	damping_report_free(&rep);
	damping_record_free(&on);
	damping_record_free(&off);
}

TEST(clipped_raw_counts_refuse_the_release)
{
	/* a 16-bit converter whose count sits at 65535 during the second hold */
	static double raw[3 * CYCLE];
	struct damping_record r;
	struct damping_options o;
	struct damping_report rep;
	struct ad_error err = TEST_ERROR;

	rng_state = 11;
	make_record(&rec_a, 10 * DEG, 12, 0.6, 0.01 * DEG);
	for (size_t i = 0; i < rec_a.n; i++)
		raw[i] = 32768 + rec_a.x[i] / DEG * 1000;
	for (size_t i = CYCLE + 300; i < CYCLE + 400; i++)
		raw[i] = 65535;
	options(&o, 1e-3);
	CHECK_INT(damping_record_init(&r, "clip", rec_a.t, rec_a.x, rec_a.n, &err), 0);
	r.raw = raw;
	r.maxdata = 65535;
	CHECK_INT(damping_find_releases(&r, 3, 0, &err), 0);
	CHECK_INT(damping_analyse(&r, NULL, &o, NULL, NULL, &rep, &err), 0);
	CHECK_INT(rep.n_ok, 2);
	CHECK(!rep.releases[1].ok);
	CHECK(strstr(rep.releases[1].error, "clipped sensor") != NULL);
	CHECK(strstr(rep.releases[1].error, "clip: release 2") != NULL);
	damping_report_free(&rep);
	/* every release clipped: nothing to analyse */
	for (size_t i = 0; i < rec_a.n; i++)
		raw[i] = 0;
	CHECK_INT(damping_analyse(&r, NULL, &o, NULL, NULL, &rep, &err), AD_ERR_NUMERIC);
	CHECK(strstr(err.msg, "no release could be analysed (3 found)") != NULL);
	damping_report_free(&rep);
	damping_record_free(&r);
}

TEST(refusals)
{
	struct damping_record r;
	struct damping_options o;
	struct damping_tare tare;
	struct ad_error err = TEST_ERROR;

	rng_state = 13;
	make_record(&rec_a, 10 * DEG, 12, 0.6, 0.01 * DEG);
	CHECK_INT(damping_record_init(&r, "short", rec_a.t, rec_a.x, DAMPING_MIN_SAMPLES - 1, &err),
		  AD_ERR_ARG);
	CHECK(strstr(err.msg, "too short") != NULL);
	rec_a.t[100] += 0.5 / FS;
	CHECK_INT(damping_record_init(&r, "jitter", rec_a.t, rec_a.x, rec_a.n, &err), AD_ERR_FORMAT);
	CHECK(strstr(err.msg, "not uniform") != NULL);
	/* a record without a hold: no release, and a tare of it is refused */
	for (size_t i = 0; i < rec_a.n; i++) {
		rec_a.t[i] = (double)i / FS;
		rec_a.x[i] = 0.01 * DEG * grand();
	}
	CHECK_INT(damping_record_init(&r, "still", rec_a.t, rec_a.x, rec_a.n, &err), 0);
	CHECK_INT(damping_find_releases(&r, 3, 0, &err), 0);
	CHECK_INT(r.n_rel, 0);
	options(&o, 1e-3);
	CHECK_INT(damping_tare_of(&r, &o, &tare, &err), AD_ERR_ARG);
	CHECK(strstr(err.msg, "no usable release") != NULL);
	damping_record_free(&r);
}

TEST(coast_down_moments)
{
	/* dW/dt = -a W - b: c_mech = I a, M_f = I b */
	double a = 0.2, b = 1.0, w0 = 10, I = 2e-3, ts = log((w0 + b / a) / (b / a)) / a;
	struct damping_record r;
	struct damping_coast c;
	struct ad_error err = TEST_ERROR;

	rng_state = 17;
	for (size_t i = 0; i < 2000; i++) {
		double t = fmin((double)i / FS, ts);
		rec_a.t[i] = (double)i / FS;
		rec_a.x[i] = (w0 + b / a) / a * (1 - exp(-a * t)) - b / a * t + 1e-4 * grand();
	}
	CHECK_INT(damping_record_init(&r, "coast", rec_a.t, rec_a.x, 2000, &err), 0);
	CHECK_INT(damping_coast_of(&r, I, &c, &err), 0);
	CHECK_REL(c.c_mech_nms, I * a, 0.01);
	CHECK_REL(c.m_f_nm, I * b, 0.01);
	CHECK_INT(damping_coast_of(&r, 0, &c, &err), 0);
	CHECK(isnan(c.c_mech_nms));
	damping_record_free(&r);
}

TEST(fit_rows_follow_the_model)
{
	struct damping_record r;
	struct damping_options o;
	struct damping_report rep;
	struct ad_error err = TEST_ERROR;
	double *rows;
	size_t n;

	rng_state = 19;
	make_record(&rec_a, 10 * DEG, 12, 0.6, 0);
	options(&o, 1e-3);
	CHECK_INT(damping_record_init(&r, "rows", rec_a.t, rec_a.x, rec_a.n, &err), 0);
	CHECK_INT(damping_find_releases(&r, 3, 0, &err), 0);
	CHECK_INT(damping_analyse(&r, NULL, &o, NULL, NULL, &rep, &err), 0);
	CHECK_INT(damping_fit_rows(&r, &rep.releases[0], 0, &rows, &n, &err), 0);
	CHECK_INT(n, r.rel[0].end - r.rel[0].release);
	for (size_t i = 0; i < n - 10; i += 50) {	/* the end may hold a sample of the next ramp */
		CHECK_NEAR(rows[5 * i], (double)i / FS, 1e-12);
		CHECK_NEAR(rows[5 * i + 4], rows[5 * i + 1] - rows[5 * i + 2], 1e-9);
		CHECK_MSG(fabs(rows[5 * i + 4]) < 1e-3, "i %zu of %zu: %g", i, n, rows[5 * i + 4]);
	}
	free(rows);
	damping_report_free(&rep);
	damping_record_free(&r);
}
