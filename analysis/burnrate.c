/*
 * burnrate.c - the burn-rate law from firings (analysis/burnrate.h; the
 * method, its sources and its figures in docs/custom-motors.md).
 *
 * The mass-flow method: with the firing's own c* = A_t int P dt / m_p the
 * nozzle passes mdot = P A_t / c* = m_p P / int P dt; the propellant burnt
 * by t is the integral of that, so the regression x(t) is where the
 * grain's burnt volume equals it (the exact integral of dx/dt =
 * mdot / (rho A_b(x)), common/grain.h), and r(t) = mdot / (rho A_b(x)).
 */
#include "analysis/burnrate.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "analysis/curve.h"
#include "common/log.h"
#include "common/util.h"

/* A density whose burnt volume is this far from the grain's is warned about. */
#define BURNRATE_DENSITY_WARN_REL 0.05
/* The serial correlation used is clamped below this (a trace of one smooth curve). */
#define BURNRATE_MAX_AUTOCORR 0.995

void burnrate_firing_free(struct burnrate_firing *f)
{
	if (!f)
		return;
	free(f->t_s);
	free(f->p_pa);
	free(f->r_mps);
	free(f->x_m);
	f->t_s = f->p_pa = f->r_mps = f->x_m = NULL;
	f->n_points = 0;
}

/* The piecewise-linear trace's value at time t (clamped to its ends); *i its segment. */
static double value_at(const double *t_s, const double *p, size_t n, double t, size_t *i)
{
	size_t a = 0;

	while (a + 1 < n && t_s[a + 1] <= t)
		a++;
	*i = a;
	if (a + 1 >= n || t <= t_s[a])
		return p[a];
	return p[a] + (p[a + 1] - p[a]) * (t - t_s[a]) / (t_s[a + 1] - t_s[a]);
}

double burnrate_knee_s(const double *t_s, const double *p, size_t n, double from_s, double to_s)
{
	double p0, p1, best = -INFINITY, best_t = from_s;
	size_t i, j;

	if (!(to_s > from_s) || n < 2)
		return from_s;
	p0 = value_at(t_s, p, n, from_s, &i);
	p1 = value_at(t_s, p, n, to_s, &j);
	for (; i < n && t_s[i] <= to_s; i++) {
		double chord, d;
		if (t_s[i] < from_s)
			continue;
		chord = p0 + (p1 - p0) * (t_s[i] - from_s) / (to_s - from_s);
		d = p[i] - chord;
		if (d > best) {
			best = d;
			best_t = t_s[i];
		}
	}
	return best_t;
}

static int input_check(const struct burnrate_input *in, struct ad_error *err)
{
	if (!(in->throat_m > 0))
		return ad_error_set(err, AD_ERR_ARG, "the burn rate needs the throat diameter");
	if (!(in->prop_mass_kg > 0))
		return ad_error_set(err, AD_ERR_ARG, "the burn rate needs the propellant mass");
	if (in->grain.count < 1 || !(in->grain.od_m > in->grain.core_m))
		return ad_error_set(err, AD_ERR_ARG, "the burn rate needs the grain (BATES)");
	if (!in->ch || !(in->ch->pressure_impulse_pa_s > 0))
		return ad_error_set(err, AD_ERR_ARG, "the burn rate needs the firing's chamber analysis");
	return 0;
}

/* Room for the points: at most every sample of the region. */
static int alloc_points(struct burnrate_firing *f, size_t n)
{
	f->t_s = malloc(n * sizeof(double));
	f->p_pa = malloc(n * sizeof(double));
	f->r_mps = malloc(n * sizeof(double));
	f->x_m = malloc(n * sizeof(double));
	return f->t_s && f->p_pa && f->r_mps && f->x_m ? 0 : AD_ERR_NOMEM;
}

/* Samples on each side of a point's pressure average (at least 0). */
static size_t smooth_half(const double *t, size_t n)
{
	double dt = (t[n - 1] - t[0]) / (double)(n - 1);
	return (size_t)floor(0.5 * BURNRATE_SMOOTH_S / dt + 0.5);
}

/*
 * The mass-flow method's points of the steady part. A point's pressure is
 * the mean over BURNRATE_SMOOTH_S around it (the whole window steady),
 * and its r is made of that mean: ln r - ln P is then free of the
 * transducer's noise, and the regressor's noise, which would pull n
 * towards 1 by (1 - n) sigma^2 / var(ln P) (errors in the regressor:
 * Fuller, Measurement Error Models, 1987, sec. 1.1), is divided by the
 * window's samples.
 */
static void steady_points(const struct burnrate_input *in, struct burnrate_firing *f)
{
	const struct chamber_result *ch = in->ch;
	const double *t = in->t_s, *p = in->p_abs_pa;
	double ip = ch->pressure_impulse_pa_s, m = in->prop_mass_kg, rho = f->density_kg_m3;
	double frac = in->steady_fraction > 0 ? in->steady_fraction : BURNRATE_STEADY_FRACTION;
	double level = ch->ambient_pa + frac * (ch->peak_pressure_pa - ch->ambient_pa);
	double xb = grain_burnout_m(&in->grain), cum, win = 0;
	size_t i = 0, h = smooth_half(t, in->n);

	while (i < in->n && t[i] < ch->region_start_s)
		i++;
	if (i == in->n)
		return;
	cum = curve_integrate(t, p, in->n, ch->region_start_s, t[i]);
	for (; i < in->n && t[i] <= ch->region_end_s; i++) {
		double x = grain_regression_of_volume(&in->grain, m * cum / ip / rho);
		double ab = grain_burn_area_m2(&in->grain, x), pm;
		int steady = i >= h && i + h < in->n && x < xb * (1.0 - BURNRATE_BURNOUT_GUARD) && ab > 0;
		for (size_t j = i - (i >= h ? h : i); steady && j <= i + h; j++)
			steady = p[j] >= level;
		if (steady) {
			size_t k = f->n_points++;
			win = 0;
			for (size_t j = i - h; j <= i + h; j++)
				win += p[j];
			pm = win / (double)(2 * h + 1);
			f->t_s[k] = t[i];
			f->p_pa[k] = pm;
			f->r_mps[k] = m * pm / ip / (rho * ab);
			f->x_m[k] = x;
		}
		if (i + 1 < in->n)
			cum += 0.5 * (p[i] + p[i + 1]) * (t[i + 1] - t[i]);
	}
}

/* Nakka's single point: the web over the time from the rise to the knee. */
static void single_point(const struct burnrate_input *in, struct burnrate_firing *f)
{
	const struct chamber_result *ch = in->ch;
	double knee = burnrate_knee_s(in->t_s, in->p_abs_pa, in->n, ch->peak_time_s, ch->action_end_s);

	f->web_m = grain_burnout_m(&in->grain);
	f->sp_start_s = ch->action_start_s;
	f->sp_knee_s = knee;
	f->sp_web_time_s = knee - ch->action_start_s;
	if (f->sp_web_time_s > 0) {
		f->sp_pressure_pa = curve_integrate(in->t_s, in->p_abs_pa, in->n, f->sp_start_s, knee) /
				    f->sp_web_time_s;
		f->sp_burn_rate_mps = f->web_m / f->sp_web_time_s;
	} else {
		f->sp_pressure_pa = f->sp_burn_rate_mps = NAN;
	}
}

int burnrate_firing_analyse(const struct burnrate_input *in, struct burnrate_firing *out,
			    struct ad_error *err)
{
	double v0, at;
	int rc;

	memset(out, 0, sizeof(*out));
	if ((rc = input_check(in, err)) < 0)
		return rc;
	v0 = grain_volume_m3(&in->grain);
	at = chamber_throat_area_m2(in->throat_m);
	out->density_kg_m3 = in->density_kg_m3 > 0 ? in->density_kg_m3 : in->prop_mass_kg / v0;
	out->burnt_fraction = in->prop_mass_kg / (out->density_kg_m3 * v0);
	out->cstar_mps = at * in->ch->pressure_impulse_pa_s / in->prop_mass_kg;
	out->impulse_rel_u = in->ch->pressure_impulse_u_pa_s / in->ch->pressure_impulse_pa_s;
	if (fabs(out->burnt_fraction - 1.0) > BURNRATE_DENSITY_WARN_REL)
		ad_warn(err, "a density of %.6g kg/m^3 makes the %.6g kg burnt %.1f %% of the grain's "
			     "volume: check the density, the mass or the grain",
			out->density_kg_m3, in->prop_mass_kg, 100.0 * out->burnt_fraction);
	if (alloc_points(out, in->n) < 0) {
		burnrate_firing_free(out);
		return ad_error_set(err, AD_ERR_NOMEM, "out of memory");
	}
	steady_points(in, out);
	single_point(in, out);
	if (out->n_points == 0) {
		burnrate_firing_free(out);
		return ad_error_set(err, AD_ERR_NUMERIC,
				    "no steady point: no sample stands %.0f %% of the peak rise above "
				    "ambient before the grain's burnout",
				    100.0 * (in->steady_fraction > 0 ? in->steady_fraction
								     : BURNRATE_STEADY_FRACTION));
	}
	out->steady_start_s = out->t_s[0];
	out->steady_end_s = out->t_s[out->n_points - 1];
	out->p_min_pa = INFINITY;
	out->p_max_pa = -INFINITY;
	for (size_t i = 0; i < out->n_points; i++) {
		out->p_min_pa = fmin(out->p_min_pa, out->p_pa[i]);
		out->p_max_pa = fmax(out->p_max_pa, out->p_pa[i]);
	}
	return 0;
}

/* ---- the fit ----------------------------------------------------------- */

/* Ordinary least squares of y on x (centred); 0, or -1 without spread. */
struct ols {
	size_t n;
	double xm, ym, sxx, slope, level;	/* y = level + slope (x - xm) */
	double s2;				/* residual variance, N - 2 */
};

static int ols_of(const double *x, const double *y, size_t n, struct ols *o)
{
	double sxy = 0, ss = 0;

	memset(o, 0, sizeof(*o));
	o->n = n;
	for (size_t i = 0; i < n; i++) {
		o->xm += x[i];
		o->ym += y[i];
	}
	o->xm /= (double)n;
	o->ym /= (double)n;
	for (size_t i = 0; i < n; i++) {
		o->sxx += (x[i] - o->xm) * (x[i] - o->xm);
		sxy += (x[i] - o->xm) * (y[i] - o->ym);
	}
	if (!(o->sxx > 1e-24 * (double)n))
		return -1;
	o->slope = sxy / o->sxx;
	o->level = o->ym;
	for (size_t i = 0; i < n; i++) {
		double u = y[i] - o->level - o->slope * (x[i] - o->xm);
		ss += u * u;
	}
	o->s2 = n > 2 ? ss / (double)(n - 2) : 0.0;
	return 0;
}

/*
 * The covariance of (level, slope) with the firings as clusters:
 * (Z'Z)^-1 sum_g (Z_g'u_g)(Z_g'u_g)' (Z'Z)^-1, Z = [1, x - xm], times
 * G/(G-1) (N-1)/(N-2). v = {var level, cov, var slope}.
 */
static void cluster_cov(const struct burnrate_firing *f, size_t k, const struct ols *o,
			double v[3])
{
	double m00 = 0, m01 = 0, m11 = 0, nn = (double)o->n, g = (double)k;

	for (size_t j = 0; j < k; j++) {
		double s0 = 0, s1 = 0;
		for (size_t i = 0; i < f[j].n_points; i++) {
			double x = log(f[j].p_pa[i]) - o->xm;
			double u = log(f[j].r_mps[i]) - o->level - o->slope * x;
			s0 += u;
			s1 += x * u;
		}
		m00 += s0 * s0;
		m01 += s0 * s1;
		m11 += s1 * s1;
	}
	{
		double c = g / (g - 1.0) * (nn - 1.0) / (nn - 2.0);
		v[0] = c * m00 / (nn * nn);
		v[1] = c * m01 / (nn * o->sxx);
		v[2] = c * m11 / (o->sxx * o->sxx);
	}
}

/* Lag-1 autocorrelation of the residuals, over neighbours within a firing. */
static double serial_corr(const struct burnrate_firing *f, size_t k, const struct ols *o)
{
	double num = 0, den = 0;

	for (size_t j = 0; j < k; j++) {
		double prev = NAN;
		for (size_t i = 0; i < f[j].n_points; i++) {
			double u = log(f[j].r_mps[i]) - o->level - o->slope * (log(f[j].p_pa[i]) - o->xm);
			den += u * u;
			if (i)
				num += u * prev;
			prev = u;
		}
	}
	return den > 0 ? num / den : 0.0;
}

/* The single points fitted alike (NAN with fewer than two distinct ones). */
static void single_point_fit(const struct burnrate_firing *f, size_t k, struct burnrate_fit *fit)
{
	double x[64], y[64];
	size_t m = 0;
	struct ols o;

	fit->sp_a = fit->sp_n = NAN;
	for (size_t j = 0; j < k && m < AD_ARRAY_SIZE(x); j++)
		if (f[j].sp_pressure_pa > 0 && f[j].sp_burn_rate_mps > 0) {
			x[m] = log(f[j].sp_pressure_pa);
			y[m++] = log(f[j].sp_burn_rate_mps);
		}
	if (m >= 2 && ols_of(x, y, m, &o) == 0) {
		fit->sp_n = o.slope;
		fit->sp_a = exp(o.level - o.slope * o.xm);
	}
}

/* The points of every firing, in logs. */
static int gather(const struct burnrate_firing *f, size_t k, double **x, double **y, size_t *n)
{
	size_t m = 0;

	*n = 0;
	for (size_t j = 0; j < k; j++)
		m += f[j].n_points;
	*x = malloc((m ? m : 1) * sizeof(double));
	*y = malloc((m ? m : 1) * sizeof(double));
	if (!*x || !*y)
		return AD_ERR_NOMEM;
	for (size_t j = 0; j < k; j++)
		for (size_t i = 0; i < f[j].n_points; i++) {
			(*x)[*n] = log(f[j].p_pa[i]);
			(*y)[(*n)++] = log(f[j].r_mps[i]);
		}
	return 0;
}

/* The fit's standard errors (the larger of the two estimates) and derived figures. */
static void fit_errors(const struct burnrate_firing *f, size_t k, const struct ols *o,
		       struct burnrate_fit *fit)
{
	double rho = serial_corr(f, k, o), infl, v[3], lv, lc, ln;
	double lpm;

	fit->residual_autocorr = rho;
	rho = fmin(fmax(rho, 0.0), BURNRATE_MAX_AUTOCORR);
	infl = (1.0 + rho) / (1.0 - rho);
	/* ordinary covariance of (level, slope) with the serial inflation ... */
	v[0] = infl * o->s2 / (double)o->n;
	v[1] = 0.0;
	v[2] = infl * o->s2 / o->sxx;
	/* ... and each firing's offset u_k: level += N_k/N u_k, slope += S_k/Sxx u_k */
	for (size_t j = 0; j < k; j++) {
		double sk = 0, u2 = f[j].impulse_rel_u * f[j].impulse_rel_u;
		double wl = (double)f[j].n_points / (double)o->n;
		for (size_t i = 0; i < f[j].n_points; i++)
			sk += log(f[j].p_pa[i]) - o->xm;
		sk /= o->sxx;
		v[0] += u2 * wl * wl;
		v[1] += u2 * wl * sk;
		v[2] += u2 * sk * sk;
	}
	fit->stderr_method = "serial+ends";
	if (k >= 3) {
		double c[3];
		cluster_cov(f, k, o, c);
		if (c[2] > v[2]) {
			memcpy(v, c, sizeof(v));
			fit->stderr_method = "cluster";
		}
	}
	/* ln a = level - n xm */
	lv = v[0] - 2.0 * o->xm * v[1] + o->xm * o->xm * v[2];
	lc = v[1] - o->xm * v[2];
	ln = v[2];
	fit->n_stderr = sqrt(ln);
	fit->ln_a_stderr = sqrt(lv);
	fit->cov_ln_a_n = lc;
	fit->a_stderr = fit->a * fit->ln_a_stderr;
	lpm = log(fit->p_mid_pa);
	fit->r_mid_mps = fit->a * pow(fit->p_mid_pa, fit->n);
	fit->r_mid_stderr_mps = fit->r_mid_mps * sqrt(fmax(lv + 2.0 * lpm * lc + lpm * lpm * ln, 0.0));
}

int burnrate_fit(const struct burnrate_firing *firings, size_t k, struct burnrate_fit *fit,
		 struct ad_error *err)
{
	double *x = NULL, *y = NULL;
	struct ols o;
	size_t n;
	int rc;

	memset(fit, 0, sizeof(*fit));
	if ((rc = gather(firings, k, &x, &y, &n)) < 0) {
		rc = ad_error_set(err, AD_ERR_NOMEM, "out of memory");
		goto out;
	}
	if (n < 3) {
		rc = ad_error_set(err, AD_ERR_NUMERIC, "%zu steady point%s: a fit needs at least 3", n,
				  n == 1 ? "" : "s");
		goto out;
	}
	if (ols_of(x, y, n, &o) != 0) {
		rc = ad_error_set(err, AD_ERR_NUMERIC,
				  "every point is at one pressure: fire through different throats to "
				  "spread the pressure");
		goto out;
	}
	fit->points = n;
	fit->firings = k;
	fit->n = o.slope;
	fit->a = exp(o.level - o.slope * o.xm);
	fit->residual_rms = sqrt(o.s2 * (double)(n - 2) / (double)n);
	fit->p_lo_pa = INFINITY;
	fit->p_hi_pa = -INFINITY;
	for (size_t j = 0; j < k; j++) {
		fit->p_lo_pa = fmin(fit->p_lo_pa, firings[j].p_min_pa);
		fit->p_hi_pa = fmax(fit->p_hi_pa, firings[j].p_max_pa);
	}
	fit->p_mid_pa = sqrt(fit->p_lo_pa * fit->p_hi_pa);
	fit_errors(firings, k, &o, fit);
	single_point_fit(firings, k, fit);
	rc = 0;
out:
	free(x);
	free(y);
	return rc;
}
