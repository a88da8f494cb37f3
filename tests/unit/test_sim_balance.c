/*
 * test_sim_balance.c - the simulated balance (daq/sim_balance.c) through
 * the device API, against closed forms: the free response after a
 * release (docs/stability.md's equation of motion with zero initial
 * rate), the pitot and temperature channels, the Coulomb decrement (Feeny-Liang) and sticking,
 * the variance of the angle driven by turbulence, determinism by seed.
 */
#include "tests/test.h"

#include <stdint.h>
#include <stdlib.h>

#include "analysis/oscill.h"
#include "daq/backend.h"

#define PI 3.14159265358979323846
#define DEG (PI / 180.0)
/* defaults of the sim: DTV-1 constants, 0.2 V/deg, 0.005 V/Pa, 0.1 V/degC */
#define K1 1.06122e-3
#define K2 1.7143e-4
#define I_L 9.1e-4

struct rec {
	size_t n;
	double *ang_deg, *pitot_pa, *temp_c;
};

/*
 * Reads n scans of the three channels at rate from the sim backend's ops
 * table directly (as tests/unit/test_sim.c does), "balance?..." being the
 * URI after "sim:"; values in physical units.
 */
static int record(const char *rest, double rate, size_t n, struct rec *r)
{
	void *priv = NULL;
	struct ad_error err = TEST_ERROR;
	struct daq_channel_req req[3] = {
		{ "angle", -1, 0, 0, DAQ_AREF_GROUND },
		{ "pitot", -1, 1, 0, DAQ_AREF_GROUND },
		{ "temperature", -1, 2, 0, DAQ_AREF_GROUND },
	};
	struct daq_stream_config cfg = { rate, 3, req, n, 0 };
	struct daq_channel_info info[3];
	uint32_t *buf = malloc(3 * n * sizeof(*buf));
	size_t got = 0;
	double actual = 0;
	int rc;

	memset(r, 0, sizeof(*r));
	if ((rc = daq_sim_ops.open(rest, &priv, &err)) ||
	    (rc = daq_sim_ops.configure(priv, &cfg, &actual, info, &err)) ||
	    (rc = daq_sim_ops.start(priv, &err))) {
		printf("  %s: %s\n", rest, err.msg);
		goto out;
	}
	while (got < n) {
		long m = daq_sim_ops.read(priv, buf + 3 * got, n - got, 1000, &err);
		if (m <= 0) {
			rc = m < 0 ? (int)m : AD_ERR_IO;
			printf("  read: %s\n", err.msg);
			goto out;
		}
		got += (size_t)m;
	}
	r->n = n;
	r->ang_deg = malloc(n * sizeof(double));
	r->pitot_pa = malloc(n * sizeof(double));
	r->temp_c = malloc(n * sizeof(double));
	for (size_t i = 0; i < n; i++) {
		r->ang_deg[i] = daq_raw_to_range(&info[0].conv, buf[3 * i]) / 0.2;
		r->pitot_pa[i] = daq_raw_to_range(&info[1].conv, buf[3 * i + 1]) / 0.005;
		r->temp_c[i] = daq_raw_to_range(&info[2].conv, buf[3 * i + 2]) / 0.1;
	}
out:
	free(buf);
	if (priv) {
		daq_sim_ops.stop(priv);
		daq_sim_ops.close(priv);
	}
	return rc;
}

static void rec_free(struct rec *r)
{
	free(r->ang_deg);
	free(r->pitot_pa);
	free(r->temp_c);
}

/* Index of the last held sample (exactly the hold value) of release number k. */
static size_t release_index(const struct rec *r, double hold_deg, size_t from)
{
	size_t i = from;
	while (i < r->n && fabs(r->ang_deg[i] - hold_deg) > 1e-4)
		i++;
	while (i + 1 < r->n && fabs(r->ang_deg[i + 1] - hold_deg) <= 1e-4)
		i++;
	return i;
}

TEST(free_response_matches_closed_form)
{
	/* 24-bit ADC: one LSB is 6e-6 deg; no sensor noise */
	struct rec r;
	double rate = 200, V = 15, rho = 101325.0 / (287.05287 * 288.15);
	double C1 = K1 * 0.5 * rho * V * V, C2 = K2 * 0.5 * rho * V;
	double wn = sqrt(C1 / I_L), D = C2 / (2 * I_L), wd = sqrt(wn * wn - D * D), worst = 0;
	size_t rel;

	CHECK_INT(record("balance?speed=max&bits=24&angle_noise_deg=0&pitot_noise_pa=0&"
			 "temp_noise_c=0&releases=1&rest_s=0.5&ramp_s=0.5&hold_s=1&decay_s=30",
			 rate, 2000, &r), 0);
	rel = release_index(&r, 10.0, 0);
	/* rest 0.5 + ramp 0.5 + hold 1 s: released at t = 2 s */
	CHECK(labs((long)rel - 400) <= 1);
	for (size_t j = 0; rel + j < r.n; j++) {
		double t = j / rate;
		double want = 10.0 * exp(-D * t) * (cos(wd * t) + D / wd * sin(wd * t));
		double e = fabs(r.ang_deg[rel + j] - want);
		if (e > worst)
			worst = e;
	}
	CHECK_MSG(worst < 2e-5, "worst deviation from the closed form %.3g deg", worst);
	/* pitot: 1/2 rho V^2 with rho = p / (R T); temperature 15 degC */
	CHECK_NEAR(r.pitot_pa[1000], 0.5 * rho * V * V, 0.01);
	CHECK_NEAR(r.temp_c[1000], 15.0, 1e-4);
	/* and the analysis of it gives DTV-1's w_n and D (reference check values) */
	{
		struct oscill_result res;
		struct ad_error err = TEST_ERROR;
		double *x = malloc((r.n - rel) * sizeof(double));
		for (size_t j = 0; rel + j < r.n; j++)
			x[j] = r.ang_deg[rel + j] * DEG;
		CHECK_INT(oscill_analyse(x, r.n - rel, rate, NULL, &res, &err), 0);
		CHECK_REL(res.damping_per_s, D, 1e-5);
		CHECK_REL(res.omega_d_rad_s, wd, 1e-6);
		CHECK_NEAR(sqrt(wd * wd + D * D), 12.68, 0.01);
		CHECK_NEAR(D, 0.865, 0.002);
		oscill_result_free(&res);
		free(x);
	}
	rec_free(&r);
}

TEST(coulomb_friction_in_the_sim)
{
	/* M_f chosen for Delta = M_f / C1 = 0.1 deg (1 % of the release) */
	struct rec r;
	double rate = 200, V = 15, rho = 101325.0 / (287.05287 * 288.15);
	double C1 = K1 * 0.5 * rho * V * V, delta = 0.1 * DEG, mf = delta * C1;
	double C2 = K2 * 0.5 * rho * V, D = C2 / (2 * I_L);
	char uri[256];
	size_t rel, n;
	struct oscill_result res;
	struct ad_error err = TEST_ERROR;
	double *x;

	snprintf(uri, sizeof(uri),
		 "balance?speed=max&bits=24&angle_noise_deg=0&releases=1&rest_s=0.5&"
		 "ramp_s=0.5&hold_s=1&decay_s=30&coulomb_nm=%.10g",
		 mf);
	CHECK_INT(record(uri, rate, 3000, &r), 0);
	rel = release_index(&r, 10.0, 0);
	n = r.n - rel;
	x = malloc(n * sizeof(double));
	for (size_t j = 0; j < n; j++)
		x[j] = r.ang_deg[rel + j] * DEG;
	CHECK_INT(oscill_analyse(x, n, rate, NULL, &res, &err), 0);
	CHECK(res.coulomb_valid);
	CHECK_REL(res.coulomb_rad, delta, 0.05);
	CHECK_REL(res.coulomb_damping_per_s, D, 0.05);
	/* it sticks within Delta of zero once the swing cannot beat M_f */
	CHECK(fabs(x[n - 1]) <= delta * 1.0001);
	CHECK_NEAR(x[n - 1], x[n - 50], 1e-12);
	oscill_result_free(&res);
	free(x);
	rec_free(&r);
}

TEST(turbulence_variance)
{
	/*
	 * white torque of one-sided density S^2 on I a'' + C2 a' + C1 a:
	 * var(a) = S^2 / (8 zeta w_n^3 I^2)  (integral of |H|^2 over f >= 0)
	 */
	struct rec r;
	double rate = 200, V = 15, rho = 101325.0 / (287.05287 * 288.15), S = 2e-4;
	double C1 = K1 * 0.5 * rho * V * V, C2 = K2 * 0.5 * rho * V;
	double wn = sqrt(C1 / I_L), zeta = C2 / (2 * sqrt(C1 * I_L));
	double want = S * S / (8 * zeta * wn * wn * wn * I_L * I_L), m = 0, v = 0;
	char uri[256];
	size_t n = 200000, skip = 2000;

	snprintf(uri, sizeof(uri),
		 "balance?speed=max&bits=24&angle_noise_deg=0&releases=0&turbulence_nm_rthz=%g&seed=4", S);
	CHECK_INT(record(uri, rate, n, &r), 0);
	for (size_t i = skip; i < n; i++)
		m += r.ang_deg[i] * DEG;
	m /= (double)(n - skip);
	for (size_t i = skip; i < n; i++)
		v += (r.ang_deg[i] * DEG - m) * (r.ang_deg[i] * DEG - m);
	v /= (double)(n - skip);
	/* ~150 independent decay times: +-12 % at 1 sigma is generous, use 25 % */
	CHECK_REL(v, want, 0.25);
	CHECK_NEAR(m, 0, 5 * sqrt(want / 150));
	rec_free(&r);
}

TEST(spring_and_zero_offset_and_seed)
{
	/* wind off (V = 0) with a torsion spring: w_n^2 = k_s / I */
	struct rec a, b, c;
	double rate = 200, ks = 0.05, wn = sqrt(ks / I_L);
	char uri[256];
	struct oscill_result res;
	struct ad_error err = TEST_ERROR;
	size_t rel, n;
	double *x;

	snprintf(uri, sizeof(uri),
		 "balance?speed=max&bits=24&airspeed_mps=0&spring_nm_per_rad=%g&friction_nms=2e-4&"
		 "angle_noise_deg=0&angle_offset_deg=0.2&releases=1&rest_s=0.5&ramp_s=0.5&hold_s=1",
		 ks);
	CHECK_INT(record(uri, rate, 1800, &a), 0);
	/* the zero offset shifts every reading: the hold reads 10.2 deg */
	rel = release_index(&a, 10.2, 0);
	CHECK(rel < 450);
	n = a.n - rel;
	x = malloc(n * sizeof(double));
	for (size_t j = 0; j < n; j++)
		x[j] = a.ang_deg[rel + j] * DEG;
	CHECK_INT(oscill_analyse(x, n, rate, NULL, &res, &err), 0);
	CHECK_REL(res.damping_per_s, 2e-4 / (2 * I_L), 1e-5);
	CHECK_REL(sqrt(res.omega_d_rad_s * res.omega_d_rad_s + res.damping_per_s * res.damping_per_s),
		  wn, 1e-6);
	CHECK_NEAR(res.offset_rad, 0.2 * DEG, 1e-7);
	oscill_result_free(&res);
	free(x);
	/* same seed, same record; another seed, another noise */
	CHECK_INT(record("balance?speed=max&seed=7&turbulence_nm_rthz=1e-4", rate, 500, &b), 0);
	CHECK_INT(record("balance?speed=max&seed=7&turbulence_nm_rthz=1e-4", rate, 500, &c), 0);
	CHECK(memcmp(b.ang_deg, c.ang_deg, 500 * sizeof(double)) == 0);
	rec_free(&c);
	CHECK_INT(record("balance?speed=max&seed=8&turbulence_nm_rthz=1e-4", rate, 500, &c), 0);
	CHECK(memcmp(b.ang_deg, c.ang_deg, 500 * sizeof(double)) != 0);
	rec_free(&a);
	rec_free(&b);
	rec_free(&c);
}

TEST(bad_options_rejected)
{
	void *priv = NULL;
	struct ad_error err = TEST_ERROR;

	CHECK_INT(daq_sim_ops.open("balance?inertia_kgm2=-1", &priv, &err), AD_ERR_ARG);
	CHECK(strstr(err.msg, "inertia_kgm2") != NULL);
	CHECK(daq_sim_ops.open("balance?wobble=3", &priv, &err) < 0);
	CHECK(strstr(err.msg, "wobble") != NULL);
	CHECK_INT(daq_sim_ops.open("balance?alternate=2", &priv, &err), AD_ERR_ARG);
	CHECK_INT(daq_sim_ops.open("balance?releases=x", &priv, &err), AD_ERR_ARG);
}
