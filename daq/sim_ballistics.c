/*
 * sim_ballistics.c - the simulated motor's internal ballistics
 * (daq/sim_ballistics.h).
 *
 * The regression obeys dx/dt = a P(x)^n with P(x) the equilibrium
 * pressure at Kn(x): t(x) = integral of dx / (a P(x)^n), computed once by
 * Simpson's rule on a fine grid of x (the integrand is smooth: the BATES
 * area is a quadratic in x), then inverted at the curve's times.
 */
#include "daq/sim_ballistics.h"

#include <math.h>
#include <stdlib.h>

#include "common/nozzle.h"
#include "common/util.h"

/* Intervals of the regression grid: Simpson's error falls as their 4th power. */
#define BALLISTICS_X_STEPS 20000

static double area_at(const struct sim_ballistics *b, double x, double xb)
{
	/* at burnout the area is that of the last burning instant */
	return grain_burn_area_m2(&b->grain, x < xb ? x : xb * (1.0 - 1e-12));
}

static double pressure_at(const struct sim_ballistics *b, double x, double xb, double at)
{
	return nozzle_equilibrium_pressure(area_at(b, x, xb) / at, b->a, b->n, b->density_kg_m3,
					   b->cstar_mps);
}

static double thrust_of(const struct sim_ballistics *b, double p, double at)
{
	double cf = b->cf > 0 ? b->cf
			      : nozzle_thrust_coefficient(b->gamma, pow(b->exit_m / b->throat_m, 2), p,
							  b->ambient_pa);
	double f = cf * p * at;

	return f > 0 ? f : 0.0;
}

/* t(x) on the grid x_k = xb k / steps. */
static int time_table(const struct sim_ballistics *b, double xb, double at, double **tx)
{
	double *t = malloc((BALLISTICS_X_STEPS + 1) * sizeof(double));

	if (!t)
		return AD_ERR_NOMEM;
	t[0] = 0.0;
	for (size_t k = 0; k < BALLISTICS_X_STEPS; k++) {
		double x0 = xb * k / BALLISTICS_X_STEPS, x1 = xb * (k + 1) / BALLISTICS_X_STEPS;
		double xs[3] = { x0, 0.5 * (x0 + x1), x1 }, f[3];
		for (int j = 0; j < 3; j++)
			f[j] = 1.0 / (b->a * pow(pressure_at(b, xs[j], xb, at), b->n));
		t[k + 1] = t[k] + (x1 - x0) / 6.0 * (f[0] + 4.0 * f[1] + f[2]);
	}
	*tx = t;
	return 0;
}

int sim_ballistics_curve(const struct sim_ballistics *b, double **t_s, double **f_n,
			 double **p_pa, size_t *n, double *burn_s, struct ad_error *err)
{
	double at = 0.25 * AD_PI * b->throat_m * b->throat_m, xb = grain_burnout_m(&b->grain);
	double *tx = NULL, *T, *F, *P, tb, h, p0;
	size_t steps, m, k = 0;

	*t_s = *f_n = *p_pa = NULL;
	p0 = pressure_at(b, 0.0, xb, at);
	if (!(p0 > b->ambient_pa))
		return ad_error_set(err, AD_ERR_ARG,
				    "sim:stand: the propellant's initial chamber pressure %.6g Pa is not above "
				    "the ambient %.6g Pa (Kn %.4g): a larger grain or a smaller throat",
				    p0, b->ambient_pa, area_at(b, 0, xb) / at);
	if (time_table(b, xb, at, &tx) < 0)
		return ad_error_set(err, AD_ERR_NOMEM, "sim:stand: out of memory");
	tb = tx[BALLISTICS_X_STEPS];
	steps = (size_t)ceil(tb / SIM_BALLISTICS_STEP_S);
	h = tb / (double)steps;
	m = steps + 4;
	T = malloc(m * sizeof(double));
	F = malloc(m * sizeof(double));
	P = malloc(m * sizeof(double));
	if (!T || !F || !P) {
		free(T), free(F), free(P), free(tx);
		return ad_error_set(err, AD_ERR_NOMEM, "sim:stand: out of memory");
	}
	T[0] = 0.0, F[0] = 0.0, P[0] = b->ambient_pa;
	for (size_t i = 0; i <= steps; i++) {
		double t = i == steps ? tb : (double)i * h, x;
		while (k + 1 < BALLISTICS_X_STEPS && tx[k + 1] <= t)
			k++;
		x = xb * ((double)k + (t - tx[k]) / (tx[k + 1] - tx[k])) / BALLISTICS_X_STEPS;
		T[i + 1] = i == 0 ? SIM_BALLISTICS_EDGE_S : t;
		P[i + 1] = pressure_at(b, fmin(x, xb), xb, at);
		F[i + 1] = thrust_of(b, P[i + 1], at);
	}
	T[steps + 2] = tb + SIM_BALLISTICS_EDGE_S;
	F[steps + 2] = 0.0;
	P[steps + 2] = b->ambient_pa;
	free(tx);
	*t_s = T, *f_n = F, *p_pa = P;
	*n = steps + 3;
	*burn_s = tb;
	return 0;
}
