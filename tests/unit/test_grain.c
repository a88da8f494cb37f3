/*
 * test_grain.c - the BATES geometry (common/grain.c) and the ideal-rocket
 * closed forms (common/nozzle.c) against independent values: openMotor
 * 0.5's own figures of the fixture motor (fixtures/openmotor/manifest.json:
 * its Kn, propellant mass, ideal c* and adjusted C_F), the isentropic flow
 * tables (gamma 1.4, Mach 2), and the relations' own identities.
 */
#include "tests/test.h"

#include <math.h>

#include "common/grain.h"
#include "common/nozzle.h"
#include "common/util.h"

/* The fixture motor (tests/openmotor/README.md): KNSU, 2 BATES 44 x 18 x 72 mm. */
#define FX_PROP_MASS_KG 0.32816322877162113
#define FX_DENSITY 1800.0
#define FX_CSTAR_IDEAL 918.8774681198789
#define FX_GAMMA 1.133

static struct grain_bates fixture_grain(void)
{
	struct grain_bates g;
	char why[200];

	CHECK(grain_parse("bates:44,18,72,2", &g, why, sizeof why) == 0);
	return g;
}

TEST(grain_parse_and_format)
{
	struct grain_bates g;
	char why[200], buf[128];

	CHECK(grain_parse("bates:44,18,72,2", &g, why, sizeof why) == 0);
	CHECK_NEAR(g.od_m, 0.044, 1e-15);
	CHECK_NEAR(g.core_m, 0.018, 1e-15);
	CHECK_NEAR(g.length_m, 0.072, 1e-15);
	CHECK_INT(g.count, 2);
	CHECK_INT(g.inhibited, GRAIN_INHIBITED_NONE);
	CHECK_STR(grain_format(&g, buf, sizeof buf), "bates:44,18,72,2");
	CHECK(grain_parse("BATES:38.1, 12.7, 60, 3, inhibited=one", &g, why, sizeof why) == 0);
	CHECK_INT(g.inhibited, GRAIN_INHIBITED_ONE);
	CHECK_INT(grain_burning_ends(&g), 1);
	CHECK_STR(grain_format(&g, buf, sizeof buf), "bates:38.1,12.7,60,3,inhibited=one");
	CHECK(grain_parse("bates:44,18,72,2,inhibited=both", &g, why, sizeof why) == 0);
	CHECK_INT(grain_burning_ends(&g), 0);

	static const char *const bad[] = {
		"bates:44,18,72", "44,18,72,2", "bates:44,18,72,0", "bates:44,18,72,2.5",
		"bates:18,44,72,2", "bates:44,18,-72,2", "bates:44,18,72,2,inhibited=top",
		"bates:44,18,72,2,x", "bates:44,18,nan,2", "bates:44,44,72,2", "bates:44,18,72,65",
	};
	for (size_t i = 0; i < AD_ARRAY_SIZE(bad); i++) {
		why[0] = '\0';
		CHECK_MSG(grain_parse(bad[i], &g, why, sizeof why) == -1, "accepted '%s'", bad[i]);
		CHECK_MSG(why[0] != '\0', "no reason for '%s'", bad[i]);
	}
	CHECK(grain_parse("bates:18,44,72,2", &g, why, sizeof why) == -1);
	CHECK(strstr(why, "core") != NULL);
}

/* openMotor's figures of the fixture grain: Kn at zero regression and its peak, the mass. */
TEST(grain_matches_openmotor_kn_and_mass)
{
	struct grain_bates g = fixture_grain();
	const double throats_mm[] = { 8, 9, 10, 11 };
	/* manifest.json firings[].openmotor.kn_initial, kn_peak */
	const double kn0[] = { 262.75, 207.60493827160494, 168.16, 138.97520661157026 };
	const double knp[] = { 289.74999703246465, 228.93827160158924, 185.43999748434499,
			       153.25619157264012 };
	double xpk;

	CHECK_REL(grain_volume_m3(&g) * FX_DENSITY, FX_PROP_MASS_KG, 1e-13);
	CHECK_NEAR(grain_web_m(&g), 0.013, 1e-15);
	CHECK_NEAR(grain_burnout_m(&g), 0.013, 1e-15);
	for (size_t i = 0; i < AD_ARRAY_SIZE(throats_mm); i++) {
		double at = 0.25 * AD_PI * pow(throats_mm[i] * 1e-3, 2);
		CHECK_REL(grain_burn_area_m2(&g, 0) / at, kn0[i], 1e-13);
		/* openMotor samples its 1 ms steps: its peak lies just below the true one */
		double pk = grain_peak_area_m2(&g, &xpk) / at;
		CHECK_REL(pk, knp[i], 1e-7);
		CHECK(pk >= knp[i]);
	}
	CHECK_NEAR(xpk, (0.072 - 2 * 0.018) / 6.0, 1e-15);
}

/* The area is the derivative of the burnt volume; the volume inverse round-trips. */
TEST(grain_area_is_volume_derivative)
{
	const char *specs[] = { "bates:44,18,72,2", "bates:44,18,72,3,inhibited=one",
				"bates:54,20,30,1", "bates:30,10,100,2,inhibited=both" };
	for (size_t s = 0; s < AD_ARRAY_SIZE(specs); s++) {
		struct grain_bates g;
		char why[128];
		CHECK(grain_parse(specs[s], &g, why, sizeof why) == 0);
		double xb = grain_burnout_m(&g), h = xb * 1e-6;
		for (int k = 1; k < 20; k++) {
			double x = xb * k / 20.0;
			double dv = (grain_burnt_volume_m3(&g, x + h) - grain_burnt_volume_m3(&g, x - h)) /
				    (2 * h);
			CHECK_REL(dv, grain_burn_area_m2(&g, x), 1e-7);
			double v = grain_burnt_volume_m3(&g, x);
			CHECK_REL(grain_regression_of_volume(&g, v), x, 1e-12);
		}
		CHECK_REL(grain_burnt_volume_m3(&g, xb), grain_volume_m3(&g), 1e-15);
		CHECK_NEAR(grain_burn_area_m2(&g, xb), 0, 0);
		CHECK_NEAR(grain_regression_of_volume(&g, 2 * grain_volume_m3(&g)), xb, 0);
		/* the peak is the largest area on a fine scan */
		double best = 0, pk = grain_peak_area_m2(&g, NULL);
		for (int k = 0; k < 100000; k++)
			best = fmax(best, grain_burn_area_m2(&g, xb * k / 100000.0));
		CHECK(pk >= best * (1 - 1e-12));
		CHECK_REL(pk, best, 1e-4);	/* a peak at burnout: the scan's last step short */
	}
	/* short grains with both ends burning: the ends meet before the web */
	struct grain_bates g;
	char why[128];
	CHECK(grain_parse("bates:60,10,20,1", &g, why, sizeof why) == 0);
	CHECK_NEAR(grain_burnout_m(&g), 0.010, 1e-15);
	CHECK_NEAR(grain_web_m(&g), 0.025, 1e-15);
}

/* Sutton eq. 3-32 against the value openMotor's Propellant.getCStar gives the fixture. */
TEST(cstar_ideal_sutton_3_32)
{
	CHECK_REL(nozzle_cstar_ideal(FX_GAMMA, 1720.0, 41.98), FX_CSTAR_IDEAL, 1e-14);
	CHECK_REL(nozzle_temperature_of_cstar(FX_GAMMA, FX_CSTAR_IDEAL, 41.98), 1720.0, 1e-13);
	CHECK(isnan(nozzle_cstar_ideal(1.0, 1720, 41.98)));
	CHECK(isnan(nozzle_cstar_ideal(1.2, -1, 41.98)));
}

/* Isentropic flow tables, gamma = 1.4, M = 2: p/p0 = 0.12780, A/A* = 1.68750. */
TEST(area_ratio_isentropic_table)
{
	double m = 2.0, g = 1.4;
	double p = pow(1 + 0.5 * (g - 1) * m * m, -g / (g - 1));

	CHECK_NEAR(p, 0.12780, 5e-6);
	CHECK_NEAR(nozzle_area_ratio(g, p), 1.68750, 5e-6);
	CHECK_REL(nozzle_exit_pressure_ratio(g, 1.6875), p, 1e-9);
	for (double e = 1.01; e < 200; e *= 1.7)
		CHECK_REL(nozzle_area_ratio(1.2, nozzle_exit_pressure_ratio(1.2, e)), e, 1e-12);
	CHECK_REL(nozzle_exit_pressure_ratio(1.4, 1.0), pow(2 / 2.4, 1.4 / 0.4), 1e-15);
	CHECK(isnan(nozzle_exit_pressure_ratio(1.4, 0.5)));
}

/*
 * Sutton eq. 3-30 against openMotor's adjusted C_F of the 9 mm fixture at
 * its average pressure (manifest: 1.5340092301085282 with its divergence,
 * throat and skin factors); and at optimum expansion the pressure term
 * vanishes.
 */
TEST(thrust_coefficient_sutton_3_30)
{
	double eps = pow(22.0 / 9.0, 2), p1 = 5044728.469884595;
	double div = 0.9829629131445341, throat = 0.99, skin = 0.99;
	double adjusted = 1.5340092301085282;
	double ideal = (adjusted / (div * throat) - (1 - skin)) / skin;
	double g = FX_GAMMA, pr, mom;

	CHECK_REL(nozzle_thrust_coefficient(g, eps, p1, NOZZLE_STD_ATMOSPHERE_PA), ideal, 1e-9);
	pr = nozzle_exit_pressure_ratio(g, eps);
	mom = sqrt(2 * g * g / (g - 1) * pow(2 / (g + 1), (g + 1) / (g - 1)) *
		   (1 - pow(pr, (g - 1) / g)));
	CHECK_REL(nozzle_thrust_coefficient(g, eps, p1, pr * p1), mom, 1e-14);
	/* vacuum: a larger pressure term */
	CHECK(nozzle_thrust_coefficient(g, eps, p1, 0) > nozzle_thrust_coefficient(g, eps, p1, 101325));
}

/* P = (Kn a rho c*)^(1/(1-n)) against openMotor's initial pressure of the 9 mm fixture. */
TEST(equilibrium_pressure_matches_openmotor)
{
	double a = 1.0073115141607291e-4, n = 0.319;
	double p = nozzle_equilibrium_pressure(207.60493827160494, a, n, FX_DENSITY, FX_CSTAR_IDEAL);

	CHECK_REL(p, 4624851.32381053, 1e-12);
	CHECK(isnan(nozzle_equilibrium_pressure(200, a, 1.0, FX_DENSITY, FX_CSTAR_IDEAL)));
}
