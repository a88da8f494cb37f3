/*
 * inertia.h - the moment of inertia I_L of model plus balance from a
 * period (reference/dynamic-stability.md, "How Mandell measured them";
 * the derivations are in docs/stability.md, "Inertia"):
 *   torsion wire: the model and a reference body of known I_s hang in turn
 *                 on the same wire, so I_L = I_s (T_L / T_s)^2;
 *   bifilar:      the model hangs level on two wires of length L a
 *                 distance d apart, I = m g0 d^2 T^2 / (16 pi^2 L).
 * A period is a number, or the natural period of a recorded oscillation.
 * Pure functions: nothing here reads files or prints.
 */
#ifndef AN_INERTIA_H
#define AN_INERTIA_H

#include <stddef.h>

#include "analysis/oscill.h"
#include "common/err.h"

/* A record shorter than this has no period worth the name. */
#define INERTIA_MIN_SAMPLES 32

struct inertia_period {
	double t_s, stderr_s;
	double damping_per_s;	/* of the fitted decay; 0 for a given period */
};

struct inertia_value {
	double kgm2, stderr_kgm2;
};

/*
 * The natural period 2 pi / w_n of a fit, w_n^2 = w_d^2 + D^2, and its
 * standard error propagated from those of w_d and D and their covariance.
 */
void inertia_period_of_fit(const struct oscill_result *fit, struct inertia_period *out);

/*
 * The natural period of the oscillation in x[0..n) (rad) sampled at
 * rate_hz: the first release oscill_find_releases sees, else the whole
 * record, fitted by oscill_analyse. AD_ERR_ARG for fewer than
 * INERTIA_MIN_SAMPLES samples; the fit's error (overdamped, ...) else.
 */
int inertia_period_of_record(const double *x, size_t n, double rate_hz,
			     struct inertia_period *out, struct ad_error *err);

/* I_L = I_s (T_L / T_s)^2; relative variances add (T's count twice). */
int inertia_torsion(double ref_kgm2, double ref_stderr_kgm2, const struct inertia_period *model,
		    const struct inertia_period *ref, struct inertia_value *out,
		    struct ad_error *err);

/*
 * I = m g0 d^2 T^2 / (16 pi^2 L). AD_ERR_RANGE when d >= 2 L (the wires
 * cannot hang a small-angle pendulum).
 */
int inertia_bifilar(double mass_kg, double mass_stderr_kg, double spacing_m,
		    double spacing_stderr_m, double length_m, double length_stderr_m,
		    const struct inertia_period *p, struct inertia_value *out,
		    struct ad_error *err);

#endif
