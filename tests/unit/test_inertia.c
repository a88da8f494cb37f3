/* Unit tests of analysis/inertia.c against independent answers: the
 * exact potential energy of two hanging wires (bifilar), a wire's
 * stiffness (torsion), and a synthetic decay of known w_n (period). */
#include "tests/test.h"

#include <stdlib.h>

#include "analysis/inertia.h"
#include "common/err.h"
#include "common/util.h"

/*
 * Height the body rises when a bifilar suspension (wires of length L a
 * distance d apart, vertical at rest) is twisted by theta: each lower end
 * moves along a chord 2 (d/2) sin(theta/2) while its top stays put.
 */
static double bifilar_rise(double d, double L, double theta)
{
	double chord = d * sin(theta / 2);
	/* L - sqrt(L^2 - c^2), written without the cancellation */
	return chord * chord / (L + sqrt(L * L - chord * chord));
}

/* The stiffness m g U''(0) by a central difference of the exact rise. */
static double bifilar_stiffness(double m, double d, double L)
{
	double h = 1e-3;	/* truncation error ~ h^2: 1e-7 relative */
	return m * AD_G0 * (bifilar_rise(d, L, h) - 2 * bifilar_rise(d, L, 0) +
			    bifilar_rise(d, L, -h)) / (h * h);
}

TEST(bifilar_matches_the_exact_geometry)
{
	/* a 20 cm rod of 52 g: I = m l^2 / 12 about its middle */
	double m = 0.052, l = 0.2, d = 0.10, L = 0.80, I = m * l * l / 12;
	double k = bifilar_stiffness(m, d, L);
	struct inertia_period p = { 2 * AD_PI * sqrt(I / k), 0, 0 };
	struct inertia_value v;
	struct ad_error err = TEST_ERROR;

	CHECK_INT(inertia_bifilar(m, 0, d, 0, L, 0, &p, &v, &err), 0);
	CHECK_REL(v.kgm2, I, 1e-6);
	CHECK_NEAR(v.stderr_kgm2, 0, 1e-20);
}

TEST(bifilar_uncertainty_adds_relative_variances)
{
	/* 1 % on the period alone is 2 % on I (T^2); 1 % on d too: sqrt(8) % */
	struct inertia_period p = { 1.31, 0.0131, 0 };
	struct inertia_value v;
	struct ad_error err = TEST_ERROR;

	CHECK_INT(inertia_bifilar(0.052, 0, 0.10, 0, 0.80, 0, &p, &v, &err), 0);
	CHECK_REL(v.stderr_kgm2 / v.kgm2, 0.02, 1e-12);
	CHECK_INT(inertia_bifilar(0.052, 0, 0.10, 0.001, 0.80, 0, &p, &v, &err), 0);
	CHECK_REL(v.stderr_kgm2 / v.kgm2, sqrt(8) / 100, 1e-12);
}

TEST(bifilar_refuses_wide_spacing)
{
	struct inertia_period p = { 1, 0, 0 };
	struct inertia_value v;
	struct ad_error err = TEST_ERROR;

	CHECK_INT(inertia_bifilar(1, 0, 3, 0, 1, 0, &p, &v, &err), AD_ERR_RANGE);
	CHECK(strstr(err.msg, "small-angle") != NULL);
	CHECK_INT(inertia_bifilar(-1, 0, 0.1, 0, 1, 0, &p, &v, &err), AD_ERR_RANGE);
}

TEST(torsion_same_wire_ratio)
{
	/* a wire of stiffness k: T = 2 pi sqrt(I / k) for either body */
	double k = 3.7e-3, is = 1.0e-3, il = 2.6e-3;
	struct inertia_period tl = { 2 * AD_PI * sqrt(il / k), 0, 0 };
	struct inertia_period ts = { 2 * AD_PI * sqrt(is / k), 0, 0 };
	struct inertia_value v;
	struct ad_error err = TEST_ERROR;

	CHECK_INT(inertia_torsion(is, 0, &tl, &ts, &v, &err), 0);
	CHECK_REL(v.kgm2, il, 1e-12);
	/* 1 % on I_s, 0.5 % on each period: sqrt(1 + 1 + 1) % */
	tl.stderr_s = 0.005 * tl.t_s;
	ts.stderr_s = 0.005 * ts.t_s;
	CHECK_INT(inertia_torsion(is, 0.01 * is, &tl, &ts, &v, &err), 0);
	CHECK_REL(v.stderr_kgm2 / v.kgm2, sqrt(3) / 100, 1e-12);
}

TEST(period_of_a_synthetic_decay)
{
	/* w_n = 12 rad/s, zeta = 0.03 at 200 Hz for 20 s: T = 2 pi / 12 */
	double rate = 200, wn = 12, zeta = 0.03, D = zeta * wn, wd = wn * sqrt(1 - zeta * zeta);
	size_t n = 4000;
	double *x = malloc(n * sizeof(*x));
	struct inertia_period p;
	struct ad_error err = TEST_ERROR;

	for (size_t i = 0; i < n; i++) {
		double t = (double)i / rate;
		x[i] = 0.1 * exp(-D * t) * sin(wd * t + 0.3);
	}
	CHECK_INT(inertia_period_of_record(x, n, rate, &p, &err), 0);
	CHECK_REL(p.t_s, 2 * AD_PI / wn, 1e-6);
	CHECK_REL(p.damping_per_s, D, 1e-4);
	CHECK(p.stderr_s >= 0 && p.stderr_s < 1e-6);
	CHECK_INT(inertia_period_of_record(x, INERTIA_MIN_SAMPLES - 1, rate, &p, &err), AD_ERR_ARG);
	CHECK(strstr(err.msg, "too short") != NULL);
	free(x);
}
