/*
 * chamber.c - a firing's chamber-pressure figures (analysis/chamber.h;
 * definitions and sources in docs/custom-motors.md).
 *
 * Steps: the action window on the reading (the curve module's crossing
 * rule at 10 % of the peak rise), the tare from the window before it,
 * the absolute pressure (gauge + ambient), the pressure impulse over the
 * region where the pressure stands above ambient, then c*, C_F, Isp and
 * Kn from the quasi-steady chamber's relations.
 */
#include "analysis/chamber.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "analysis/curve.h"
#include "common/log.h"
#include "common/nozzle.h"
#include "common/util.h"

/*
 * The tare's outlier rule: samples farther than 3.5 robust standard
 * deviations (1.4826 MAD) from the window's median are dropped
 * (Iglewicz & Hoaglin, How to Detect and Handle Outliers, 1993), as the
 * thrust's tare does (docs/analysis.md).
 */
#define CHAMBER_OUTLIER_Z 3.5
#define CHAMBER_MAD_SIGMA 1.4826

/* A rise this small against the peak is the arithmetic's rounding, taken as none. */
#define CHAMBER_ZERO_REL 1e-12

void chamber_options_default(struct chamber_options *o)
{
	memset(o, 0, sizeof(*o));
	o->reference = CHAMBER_GAUGE;
}

double chamber_throat_area_m2(double throat_m)
{
	return throat_m > 0 ? 0.25 * AD_PI * throat_m * throat_m : NAN;
}

int chamber_reference_parse(const char *word, enum chamber_reference *ref)
{
	if (word && strcasecmp(word, "gauge") == 0)
		*ref = CHAMBER_GAUGE;
	else if (word && strcasecmp(word, "absolute") == 0)
		*ref = CHAMBER_ABSOLUTE;
	else
		return -1;
	return 0;
}

const char *chamber_reference_name(enum chamber_reference ref)
{
	return ref == CHAMBER_ABSOLUTE ? "absolute" : "gauge";
}

const char *chamber_ambient_source_name(enum chamber_ambient_source s)
{
	static const char *const names[] = { "given", "record", "standard" };
	return (unsigned)s < AD_ARRAY_SIZE(names) ? names[s] : "given";
}

static int cmp_double(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;
	return (x > y) - (x < y);
}

static double median_sorted(const double *s, size_t n)
{
	return n % 2 ? s[n / 2] : 0.5 * (s[n / 2 - 1] + s[n / 2]);
}

/* The MAD-trimmed mean and standard deviation of p[0..n). */
static int robust_level(const double *p, size_t n, double *level, double *sd, size_t *kept)
{
	double *s = malloc(n * sizeof(double)), med, mad, lim, sum = 0, sq = 0;
	size_t k = 0;

	if (!s)
		return AD_ERR_NOMEM;
	memcpy(s, p, n * sizeof(double));
	qsort(s, n, sizeof(double), cmp_double);
	med = median_sorted(s, n);
	for (size_t i = 0; i < n; i++)
		s[i] = fabs(p[i] - med);
	qsort(s, n, sizeof(double), cmp_double);
	mad = median_sorted(s, n);
	lim = CHAMBER_OUTLIER_Z * CHAMBER_MAD_SIGMA * mad;
	for (size_t i = 0; i < n; i++)
		if (fabs(p[i] - med) <= lim || mad == 0) {
			sum += p[i];
			k++;
		}
	*level = sum / (double)k;
	for (size_t i = 0; i < n; i++)
		if (fabs(p[i] - med) <= lim || mad == 0)
			sq += (p[i] - *level) * (p[i] - *level);
	*sd = k > 1 ? sqrt(sq / (double)(k - 1)) : NAN;
	*kept = k;
	free(s);
	return 0;
}

static int check_input(const double *t, const double *p, size_t n, struct ad_error *err)
{
	if (n < 3)
		return ad_error_set(err, AD_ERR_RANGE, "a pressure trace needs at least 3 samples, got %zu",
				    n);
	for (size_t i = 0; i < n; i++) {
		if (!isfinite(t[i]) || !isfinite(p[i]))
			return ad_error_set(err, AD_ERR_FORMAT, "pressure sample %zu is not a finite number",
					    i + 1);
		if (i && !(t[i] > t[i - 1]))
			return ad_error_set(err, AD_ERR_FORMAT,
					    "pressure sample %zu: time %.9g does not increase", i + 1, t[i]);
	}
	return 0;
}

/* The crossing rule of the record's sampling (curve.h). */
static size_t guard_run(const double *t, size_t n)
{
	double rate = (double)(n - 1) / (t[n - 1] - t[0]);
	return curve_guard_run(rate, 0);
}

/*
 * The tare (pre-ignition level) and the ambient, from the raw reading:
 * the window before the coarse action start.
 */
static int tare_and_ambient(const double *t, const double *p, size_t n, double start_s,
			    const struct chamber_options *o, struct chamber_result *r,
			    struct ad_error *err)
{
	size_t m = 0;
	int rc;

	while (m < n && t[m] < start_s - CHAMBER_TARE_GUARD_S)
		m++;
	r->tare_pa = 0.0;
	r->noise_rms_pa = NAN;
	r->tare_samples = 0;
	if (m >= CHAMBER_TARE_MIN_SAMPLES) {
		double level, sd;
		size_t kept;
		if ((rc = robust_level(p, m, &level, &sd, &kept)) < 0)
			return ad_error_set(err, rc, "out of memory");
		r->tare_pa = level;
		r->noise_rms_pa = sd;
		r->tare_samples = kept;
	}
	if (o->ambient_pa > 0) {
		r->ambient_pa = o->ambient_pa;
		r->ambient_source = CHAMBER_AMBIENT_GIVEN;
	} else if (o->reference == CHAMBER_ABSOLUTE && r->tare_samples) {
		r->ambient_pa = r->tare_pa;
		r->ambient_source = CHAMBER_AMBIENT_RECORD;
	} else {
		r->ambient_pa = NOZZLE_STD_ATMOSPHERE_PA;
		r->ambient_source = CHAMBER_AMBIENT_STANDARD;
		ad_warn(err, "no ambient pressure given (rig [rig] ambient_pa or --ambient-pa): "
			     "the %s pressure is taken above the standard atmosphere, %.0f Pa",
			o->reference == CHAMBER_ABSOLUTE ? "absolute transducer's (no pre-ignition samples)"
							 : "gauge",
			NOZZLE_STD_ATMOSPHERE_PA);
	}
	/* an absolute transducer without a tare window: its reading less the ambient */
	if (o->reference == CHAMBER_ABSOLUTE && !r->tare_samples)
		r->tare_pa = r->ambient_pa;
	return 0;
}

/* The largest step of g across a sample period that touches [a_s, b_s]. */
static double largest_step(const double *t, const double *g, size_t n, double a_s, double b_s)
{
	double step = 0;

	for (size_t i = 0; i + 1 < n; i++)
		if (t[i + 1] >= a_s && t[i] <= b_s)
			step = fmax(step, fabs(g[i + 1] - g[i]));
	return step;
}

/* The pressure impulse's standard uncertainty (chamber.h). */
static double impulse_uncertainty(const double *t, const double *g, size_t n,
				  const struct chamber_result *r)
{
	double dt = (t[n - 1] - t[0]) / (double)(n - 1);
	double s0 = largest_step(t, g, n, r->region_start_s, r->action_start_s);
	double s1 = largest_step(t, g, n, r->action_end_s, r->region_end_s);
	double u2 = (s0 * s0 + s1 * s1) * dt * dt / 12.0;

	if (isfinite(r->noise_rms_pa) && r->tare_samples) {
		double len = r->region_end_s - r->region_start_s, s2 = r->noise_rms_pa * r->noise_rms_pa;
		u2 += s2 * dt * len;				/* the noise over the region */
		u2 += s2 / (double)r->tare_samples * len * len;	/* the tare's, all along it */
	}
	return sqrt(u2);
}

/* c*, C_F, Isp and Kn from the integral and the motor's values. */
static void performance(double total_impulse_ns, const struct chamber_options *o,
			struct chamber_result *r)
{
	double at = chamber_throat_area_m2(o->throat_m), ip = r->pressure_impulse_pa_s;

	r->throat_area_m2 = at;
	r->cstar_mps = r->thrust_coefficient = r->isp_s = NAN;
	r->kn_initial = r->kn_peak = NAN;
	if (isfinite(at) && o->prop_mass_kg > 0)
		r->cstar_mps = at * ip / o->prop_mass_kg;
	if (isfinite(at) && isfinite(total_impulse_ns))
		r->thrust_coefficient = total_impulse_ns / (at * ip);
	if (o->prop_mass_kg > 0 && isfinite(total_impulse_ns))
		r->isp_s = total_impulse_ns / (o->prop_mass_kg * AD_G0);
	if (isfinite(at) && o->has_grain) {
		r->kn_initial = grain_burn_area_m2(&o->grain, 0.0) / at;
		r->kn_peak = grain_peak_area_m2(&o->grain, NULL) / at;
	}
}

int chamber_analyse(const double *t_s, const double *p_pa, size_t n, double total_impulse_ns,
		    const struct chamber_options *o, struct chamber_result *r, double *p_abs_out,
		    struct ad_error *err)
{
	struct curve_window w;
	double *g = NULL;
	size_t run;
	int rc;

	memset(r, 0, sizeof(*r));
	r->samples = n;
	r->reference = o->reference;
	if ((rc = check_input(t_s, p_pa, n, err)) < 0)
		return rc;
	run = guard_run(t_s, n);
	/* the coarse window on the reading itself places the tare window */
	{
		double base = p_pa[0];
		if (!(g = malloc(n * sizeof(double))))
			return ad_error_set(err, AD_ERR_NOMEM, "out of memory");
		for (size_t i = 0; i < n; i++)
			g[i] = p_pa[i] - base;
		rc = curve_burn_window(t_s, g, n, CHAMBER_ACTION_FRACTION, run, &w, NULL);
		if (rc == 0)
			rc = tare_and_ambient(t_s, p_pa, n, w.ignition_s, o, r, err);
		if (rc < 0 && rc != AD_ERR_NUMERIC)
			goto out;
	}
	/* the rise above ambient, gauge */
	for (size_t i = 0; i < n; i++)
		g[i] = p_pa[i] - r->tare_pa;
	if ((rc = curve_burn_window(t_s, g, n, CHAMBER_ACTION_FRACTION, run, &w, NULL)) < 0 ||
	    !(w.peak_n > 0)) {
		double pk = g[0];
		for (size_t i = 1; i < n; i++)
			pk = fmax(pk, g[i]);
		rc = ad_error_set(err, AD_ERR_NUMERIC,
				  "no pressure rise found: the largest reading is %.6g Pa above the "
				  "pre-ignition level", pk);
		goto out;
	}
	/* a clean trace's quiet samples are zero, not the tare's rounding above it */
	for (size_t i = 0; i < n; i++)
		if (fabs(g[i]) <= CHAMBER_ZERO_REL * w.peak_n)
			g[i] = 0.0;
	r->cut_off = w.starts_in_burn || w.ends_in_burn;
	r->action_start_s = w.ignition_s;
	r->action_end_s = w.burnout_s;
	r->action_time_s = w.burn_time_s;
	r->peak_pressure_pa = w.peak_n + r->ambient_pa;
	r->peak_time_s = w.peak_time_s;
	r->average_pressure_pa = w.burn_time_s > 0 ? w.window_impulse_ns / w.burn_time_s + r->ambient_pa
						   : r->peak_pressure_pa;
	curve_thrust_region(t_s, g, n, w.ignition_s, w.burnout_s, &r->region_start_s,
			    &r->region_end_s);
	r->pressure_impulse_pa_s = curve_integrate(t_s, g, n, r->region_start_s, r->region_end_s) +
				   r->ambient_pa * (r->region_end_s - r->region_start_s);
	r->pressure_impulse_u_pa_s = impulse_uncertainty(t_s, g, n, r);
	performance(total_impulse_ns, o, r);
	if (p_abs_out)
		for (size_t i = 0; i < n; i++)
			p_abs_out[i] = g[i] + r->ambient_pa;
	rc = 0;
out:
	free(g);
	return rc;
}
