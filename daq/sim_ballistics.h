/*
 * sim_ballistics.h - the simulated stand's solid motor from its
 * propellant and geometry (private to daq/sim_stand.c; user documentation:
 * docs/sim.md, "A motor from its propellant").
 *
 * The quasi-steady chamber (Sutton & Biblarz ch. 12; Nakka, "Chamber
 * Pressure"): at regression x the BATES grains burn A_b(x) (common/grain.h),
 * the pressure is P = (Kn a rho c*)^(1/(1-n)) with Kn = A_b / A_t, the
 * surface regresses at r = a P^n, and the thrust is C_F P A_t with C_F
 * from gamma and the area ratio (Sutton eq. 3-30, common/nozzle.h) or
 * given. The same definitions as the analysis (analysis/chamber.h), so
 * that a simulated firing's c* and C_F have closed forms.
 */
#ifndef DAQ_SIM_BALLISTICS_H
#define DAQ_SIM_BALLISTICS_H

#include <stddef.h>

#include "common/err.h"
#include "common/grain.h"

struct sim_ballistics {
	double a, n;		/* r = a P^n, m/s and Pa (absolute) */
	double density_kg_m3;
	double cstar_mps;
	double gamma;		/* ratio of specific heats of the exhaust */
	struct grain_bates grain;
	double throat_m;
	double exit_m;		/* 0: cf given */
	double cf;		/* > 0: the thrust coefficient, constant; 0: from gamma and exit */
	double ambient_pa;
};

/* The curve's time step during the burn (s): P(t) between points is linear. */
#define SIM_BALLISTICS_STEP_S 1e-4
/* The rise at ignition and the fall at burnout last this long (the quasi-steady jump). */
#define SIM_BALLISTICS_EDGE_S 1e-6

/*
 * The motor's thrust F (N) and absolute chamber pressure P (Pa) at the
 * times T (s from ignition; T[0] = 0 with F = 0 and P = ambient, the jump
 * to the initial pressure within SIM_BALLISTICS_EDGE_S, points every
 * SIM_BALLISTICS_STEP_S or less, burnout and the fall back to ambient).
 * The three arrays are malloc'd (*n points); *burn_s the time from
 * ignition to burnout (the exact integral of dt = dx / (a P(x)^n) over
 * the burnout regression). Errors (AD_ERR_ARG): a pressure not above
 * ambient, a grain that burns out at once.
 */
int sim_ballistics_curve(const struct sim_ballistics *b, double **t_s, double **f_n,
			 double **p_pa, size_t *n, double *burn_s, struct ad_error *err);

#endif
