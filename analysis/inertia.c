/*
 * inertia.c - moment of inertia from torsion-wire and bifilar periods
 * (inertia.h).
 */
#include "analysis/inertia.h"

#include <math.h>
#include <stdlib.h>

#include "common/util.h"

static double sq(double v)
{
	return v * v;
}

void inertia_period_of_fit(const struct oscill_result *r, struct inertia_period *out)
{
	double wn = hypot(r->omega_d_rad_s, r->damping_per_s);

	out->t_s = 2 * AD_PI / wn;
	/* d wn = (w dw + D dD) / wn; dT = T dwn / wn */
	out->stderr_s = out->t_s / (wn * wn) *
			sqrt(sq(r->omega_d_rad_s * r->omega_d_stderr_rad_s) +
			     sq(r->damping_per_s * r->damping_stderr_per_s) +
			     2 * r->omega_d_rad_s * r->damping_per_s * r->cov_damping_omega);
	out->damping_per_s = r->damping_per_s;
}

int inertia_period_of_record(const double *x, size_t n, double rate_hz,
			     struct inertia_period *out, struct ad_error *err)
{
	struct ad_error quiet = AD_ERROR_INIT(ad_error_log(err));
	struct oscill_release *rel = NULL;
	struct oscill_result r;
	size_t nrel = 0, a = 0, b = n;
	int rc;

	if (n < INERTIA_MIN_SAMPLES)
		return ad_error_set(err, AD_ERR_ARG, "%zu samples: too short for a period", n);
	/* no release (a record of the swing alone) is not an error: all of it then */
	if (oscill_find_releases(x, n, rate_hz, NULL, &rel, &nrel, &quiet) == 0 && nrel > 0) {
		a = rel[0].release;
		b = rel[0].end;
	}
	free(rel);
	rc = oscill_analyse(x + a, b - a, rate_hz, NULL, &r, err);
	if (rc == 0)
		inertia_period_of_fit(&r, out);
	oscill_result_free(&r);
	return rc;
}

int inertia_torsion(double ref_kgm2, double ref_stderr_kgm2, const struct inertia_period *model,
		    const struct inertia_period *ref, struct inertia_value *out,
		    struct ad_error *err)
{
	double rel2;

	if (!(ref_kgm2 > 0) || !(model->t_s > 0) || !(ref->t_s > 0))
		return ad_error_set(err, AD_ERR_RANGE,
				    "torsion: the reference inertia and both periods must be > 0");
	/* same wire, same stiffness k: I = k (T / 2 pi)^2, so I_L / I_s = (T_L / T_s)^2 */
	out->kgm2 = ref_kgm2 * sq(model->t_s / ref->t_s);
	rel2 = sq(ref_stderr_kgm2 / ref_kgm2) + sq(2 * model->stderr_s / model->t_s) +
	       sq(2 * ref->stderr_s / ref->t_s);
	out->stderr_kgm2 = out->kgm2 * sqrt(rel2);
	return 0;
}

int inertia_bifilar(double m, double m_se, double d, double d_se, double L, double L_se,
		    const struct inertia_period *p, struct inertia_value *out, struct ad_error *err)
{
	double rel2;

	if (!(m > 0) || !(d > 0) || !(L > 0) || !(p->t_s > 0))
		return ad_error_set(err, AD_ERR_RANGE,
				    "bifilar: mass, spacing, length and period must be > 0");
	if (d >= 2 * L)
		return ad_error_set(err, AD_ERR_RANGE,
				    "bifilar: spacing %g m with wires of %g m: not a small-angle "
				    "pendulum", d, L);
	/*
	 * Wires a distance d apart: twisting by theta tilts each by
	 * (d/2) theta / L, each carries m g / 2, so the restoring moment
	 * is m g (d/2)^2 theta / L and I = m g d^2 T^2 / (16 pi^2 L).
	 */
	out->kgm2 = m * AD_G0 * d * d * p->t_s * p->t_s / (16 * AD_PI * AD_PI * L);
	rel2 = sq(m_se / m) + sq(2 * d_se / d) + sq(L_se / L) + sq(2 * p->stderr_s / p->t_s);
	out->stderr_kgm2 = out->kgm2 * sqrt(rel2);
	return 0;
}
