/*
 * nozzle.c - ideal-rocket closed forms (common/nozzle.h; Sutton &
 * Biblarz ch. 3, eqs. 3-25, 3-30, 3-32).
 */
#include "common/nozzle.h"

#include <math.h>

/* (2/(g+1))^((g+1)/(g-1)): the factor under the root of eqs. 3-30 and 3-32. */
static double choke_factor(double g)
{
	return pow(2.0 / (g + 1.0), (g + 1.0) / (g - 1.0));
}

double nozzle_cstar_ideal(double gamma, double temperature_k, double molar_mass_kg_kmol)
{
	double r;

	if (!(gamma > 1.0) || !(temperature_k > 0) || !(molar_mass_kg_kmol > 0))
		return NAN;
	r = NOZZLE_R_UNIVERSAL / molar_mass_kg_kmol;
	return sqrt(gamma * r * temperature_k) / (gamma * sqrt(choke_factor(gamma)));
}

double nozzle_temperature_of_cstar(double gamma, double cstar_mps, double molar_mass_kg_kmol)
{
	double r;

	if (!(gamma > 1.0) || !(cstar_mps > 0) || !(molar_mass_kg_kmol > 0))
		return NAN;
	r = NOZZLE_R_UNIVERSAL / molar_mass_kg_kmol;
	/* c*^2 gamma^2 factor = gamma R T */
	return cstar_mps * cstar_mps * gamma * choke_factor(gamma) / r;
}

double nozzle_area_ratio(double gamma, double pressure_ratio)
{
	double g = gamma, p = pressure_ratio, inv;

	if (!(g > 1.0) || !(p > 0 && p < 1))
		return NAN;
	inv = pow((g + 1.0) / 2.0, 1.0 / (g - 1.0)) * pow(p, 1.0 / g) *
	      sqrt((g + 1.0) / (g - 1.0) * (1.0 - pow(p, (g - 1.0) / g)));
	return 1.0 / inv;
}

double nozzle_exit_pressure_ratio(double gamma, double area_ratio)
{
	double crit, lo, hi;

	if (!(gamma > 1.0) || !(area_ratio >= 1.0) || !isfinite(area_ratio))
		return NAN;
	crit = pow(2.0 / (gamma + 1.0), gamma / (gamma - 1.0));
	if (area_ratio == 1.0)
		return crit;
	/* the area ratio falls from infinity at p -> 0 to 1 at the critical ratio */
	lo = 0.0;
	hi = crit;
	for (int i = 0; i < 400 && hi - lo > 1e-15 * hi; i++) {
		double mid = 0.5 * (lo + hi);
		if (nozzle_area_ratio(gamma, mid) > area_ratio)
			lo = mid;
		else
			hi = mid;
	}
	return 0.5 * (lo + hi);
}

double nozzle_thrust_coefficient(double gamma, double expansion, double p1_pa, double p3_pa)
{
	double g = gamma, pr = nozzle_exit_pressure_ratio(gamma, expansion), mom;

	if (!isfinite(pr) || !(p1_pa > 0) || !(p3_pa >= 0))
		return NAN;
	mom = sqrt(2.0 * g * g / (g - 1.0) * choke_factor(g) * (1.0 - pow(pr, (g - 1.0) / g)));
	return mom + (pr * p1_pa - p3_pa) / p1_pa * expansion;
}

double nozzle_equilibrium_pressure(double kn, double a, double n, double density_kg_m3,
				   double cstar_mps)
{
	if (!(kn > 0) || !(a > 0) || !(n < 1.0) || !(density_kg_m3 > 0) || !(cstar_mps > 0))
		return NAN;
	return pow(kn * a * density_kg_m3 * cstar_mps, 1.0 / (1.0 - n));
}
