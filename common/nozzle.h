/*
 * nozzle.h - the ideal-rocket closed forms of a quasi-steady solid motor
 * (Sutton & Biblarz, Rocket Propulsion Elements, ch. 3; Nakka, "Solid
 * Rocket Motor Theory - Chamber Pressure", nakka-rocketry.net): the ideal
 * characteristic velocity (Sutton eq. 3-32), the area ratio of a pressure
 * ratio (eq. 3-25) and its inverse, the thrust coefficient with the
 * pressure term (eq. 3-30), and the equilibrium chamber pressure
 * P = (Kn a rho c*)^(1/(1-n)). Every pressure is absolute, in Pa.
 * Pure functions shared by the simulator and the analysis.
 */
#ifndef AD_NOZZLE_H
#define AD_NOZZLE_H

/* Universal gas constant, J/(kmol K) (CODATA 2018: 8.314462618 J/(mol K)). */
#define NOZZLE_R_UNIVERSAL 8314.462618
/* Standard atmosphere at sea level, Pa (ISO 2533). */
#define NOZZLE_STD_ATMOSPHERE_PA 101325.0

/*
 * Ideal c* = sqrt(gamma R T) / (gamma sqrt((2/(gamma+1))^((gamma+1)/(gamma-1))))
 * with R = NOZZLE_R_UNIVERSAL / molar mass (Sutton eq. 3-32), m/s.
 * molar_mass_kg_kmol is in kg/kmol (= g/mol); NAN unless gamma > 1, T, M > 0.
 */
double nozzle_cstar_ideal(double gamma, double temperature_k, double molar_mass_kg_kmol);
/*
 * The chamber temperature T (K) at which a gas of this gamma and molar
 * mass has the ideal c* cstar_mps (eq. 3-32 solved for T): how a
 * measured c* is given to a tool that takes T, M and gamma.
 */
double nozzle_temperature_of_cstar(double gamma, double cstar_mps, double molar_mass_kg_kmol);

/*
 * Area ratio A_exit / A_throat of the isentropic expansion to the
 * pressure ratio p_exit / p_chamber (0 < ratio < 1) (Sutton eq. 3-25).
 */
double nozzle_area_ratio(double gamma, double pressure_ratio);
/*
 * The supersonic exit pressure ratio p_exit / p_chamber of an area ratio
 * (>= 1; 1 gives the critical ratio), by bisection on eq. 3-25 (to a
 * relative 1e-15). NAN for an area ratio below 1 or gamma <= 1.
 */
double nozzle_exit_pressure_ratio(double gamma, double area_ratio);
/*
 * Thrust coefficient (Sutton eq. 3-30) of an ideal nozzle of area ratio
 * expansion at chamber pressure p1 and ambient p3:
 *   C_F = sqrt(2 g^2/(g-1) (2/(g+1))^((g+1)/(g-1)) (1 - (p2/p1)^((g-1)/g)))
 *         + (p2 - p3) / p1 * expansion,
 * p2 / p1 = nozzle_exit_pressure_ratio(gamma, expansion).
 */
double nozzle_thrust_coefficient(double gamma, double expansion, double p1_pa, double p3_pa);

/*
 * Equilibrium chamber pressure of the quasi-steady chamber: the mass
 * generated rho A_b a P^n equals the nozzle's P A_t / c*, so
 * P = (Kn a rho c*)^(1/(1-n)), Pa (a in m/(s Pa^n), n < 1).
 */
double nozzle_equilibrium_pressure(double kn, double a, double n, double density_kg_m3,
				   double cstar_mps);

#endif
