/*
 * predict.c - closed-form flight prediction (Gearhart 1992, "Approximate
 * Closed-Form Flight Performance Prediction Equations", eqs 1-19),
 * Caporaso's approximation ("Model Rocket Altitude Calculations", 1968),
 * Cd fits, optimum mass and Mandell's dynamic stability along the flight;
 * the numerical integration is in predict_numeric.c. See predict.h for the contract of each function.
 */
#include "analysis/predict.h"
#include "analysis/predict_check.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_min.h>
#include <gsl/gsl_roots.h>

#include "analysis/curve.h"
#include "common/util.h"

#define LN2 0.69314718055994530942

/*
 * GSL's default error handler aborts the process; a library must return
 * codes instead. Turning it off is process-wide and idempotent, so every
 * solve asks for it (as analysis/oscill.c does) rather than remembering
 * in a static flag that it once did.
 */
static void gsl_quiet(void)
{
	gsl_set_error_handler_off();
}

void predict_input_init(struct predict_input *in)
{
	memset(in, 0, sizeof(*in));
	in->rho_kg_m3 = PREDICT_RHO0_KG_M3;
	in->g_mps2 = AD_G0;
}

double predict_drag_k(double rho_kg_m3, double cd, double diameter_m)
{
	return AD_PI / 8.0 * rho_kg_m3 * cd * diameter_m * diameter_m;	/* eq 4 */
}

double predict_density_eq19(double temp_f, double site_alt_m)
{
	/* eq 19: ideal-gas temperature correction, exponential altitude fit */
	return PREDICT_RHO0_KG_M3 * (PREDICT_T0_RANKINE / (459.67 + temp_f)) *
	       exp(-site_alt_m / PREDICT_DENSITY_SCALE_M);
}

double predict_fahrenheit_to_kelvin(double temp_f)
{
	/* the one unit table (common/units.h) */
	return ad_unit_to_si(ad_unit_find("degF", AD_Q_TEMPERATURE), temp_f);
}

double predict_speed_of_sound(double temp_k)
{
	return sqrt(PREDICT_GAMMA_AIR * PREDICT_R_AIR_J_KGK * temp_k);
}

/*
 * ln cosh x without overflow for large x and without the cancellation of
 * log(cosh x) for small x (cosh x - 1 = 2 sinh^2(x/2)).
 */
static double lncosh(double x)
{
	x = fabs(x);
	if (x < 20.0) {
		double s = sinh(0.5 * x);
		return log1p(2.0 * s * s);
	}
	return x - LN2 + log1p(exp(-2.0 * x));
}

static int finite_nonneg(double v)
{
	return isfinite(v) && v >= 0.0;
}

static int finite_pos(double v)
{
	return isfinite(v) && v > 0.0;
}

/* v must be finite and > 0 (strict) or >= 0: else "WHAT must be > 0 UNIT, got V". */
static int check_bound(double v, int strict, const char *what, const char *unit,
		       struct ad_error *err)
{
	if (strict ? finite_pos(v) : finite_nonneg(v))
		return 0;
	return ad_error_set(err, AD_ERR_RANGE, "%s must be %s 0%s%s, got %g", what,
			    strict ? ">" : ">=", unit[0] ? " " : "", unit, v);
}

/* The check of every model's inputs (analysis/predict_check.h). */
int predict_check_input(const struct predict_input *in, int need_motor_avg,
			double *m_avg, double *m_b, double *m0, double *k,
			struct ad_error *err)
{
	int rc;

	if (need_motor_avg &&
	    ((rc = check_bound(in->thrust_n, 1, "average thrust", "N", err)) ||
	     (rc = check_bound(in->burn_time_s, 1, "burn time", "s", err))))
		return rc;
	if ((rc = check_bound(in->empty_mass_kg, 0, "empty mass", "kg", err)) ||
	    (rc = check_bound(in->motor_mass_kg, 1, "motor mass", "kg", err)) ||
	    (rc = check_bound(in->prop_mass_kg, 0, "propellant mass", "kg", err)))
		return rc;
	if (in->prop_mass_kg >= in->motor_mass_kg)
		return ad_error_set(err, AD_ERR_RANGE,
				    "propellant mass %g kg must be less than the motor mass %g kg",
				    in->prop_mass_kg, in->motor_mass_kg);
	if ((rc = check_bound(in->g_mps2, 1, "g", "m/s^2", err)) ||
	    (rc = check_bound(in->rho_kg_m3, 1, "air density", "kg/m^3", err)))
		return rc;
	if (in->k_kg_per_m != 0.0) {
		if ((rc = check_bound(in->k_kg_per_m, 1, "drag constant k", "kg/m", err)))
			return rc;
		*k = in->k_kg_per_m;
	} else {
		if ((rc = check_bound(in->diameter_m, 1, "body diameter", "m", err)) ||
		    (rc = check_bound(in->cd, 1, "drag coefficient", "", err)))
			return rc;
		*k = predict_drag_k(in->rho_kg_m3, in->cd, in->diameter_m);
	}
	*m0 = in->empty_mass_kg + in->motor_mass_kg;
	*m_avg = *m0 - 0.5 * in->prop_mass_kg;		/* eq 2 */
	*m_b = *m0 - in->prop_mass_kg;			/* eq 10 */
	return 0;
}

/*
 * tanh x and ln cosh x for x >= 0 from one exponential: with
 * em = e^{-2x} - 1, tanh x = -em / (2 + em) and ln cosh x = x +
 * log1p(em / 2); below x = 0.5 ln cosh goes through sinh to avoid the
 * cancellation of x against log1p.
 */
static void tanh_lncosh(double x, double *th, double *lc)
{
	double em = expm1(-2.0 * x);

	*th = -em / (2.0 + em);
	*lc = x < 0.5 ? lncosh(x) : x + log1p(0.5 * em);
}

/* The closed form on already-checked numbers (the hot path of the fits). */
static void closed_form(double F, double t_b, double m, double m_b, double m0, double k,
			double g, struct predict_result *r)
{
	double w = F - m * g;				/* net boost force without drag */
	double swk = sqrt(w * k);
	double a = swk / m;				/* eqs 6, 8 */
	double vtc = sqrt(m_b * g / k);
	double th, lc;

	tanh_lncosh(a * t_b, &th, &lc);
	r->avg_boost_mass_kg = m;
	r->burnout_mass_kg = m_b;
	r->launch_mass_kg = m0;
	r->k_kg_per_m = k;
	r->thrust_to_weight = F / (m0 * g);
	r->boost_terminal_mps = swk / k;		/* sqrt(w / k) */
	r->boost_rate_per_s = a;
	r->coast_terminal_mps = vtc;
	r->burnout_velocity_mps = r->boost_terminal_mps * th;		/* eq 6 */
	r->burnout_altitude_m = m / k * lc;				/* eq 8 */
	/* u = v_b / v_tc: eq 13's atan argument; u^2 = k v_b^2 / (m_b g) of eq 17 */
	double u = r->burnout_velocity_mps / vtc;
	r->coast_time_s = vtc / g * atan(u);				/* eq 13 */
	r->coast_height_m = m_b / (2.0 * k) * log1p(u * u);		/* eq 17 */
	r->apogee_m = r->burnout_altitude_m + r->coast_height_m;
	r->time_to_apogee_s = t_b + r->coast_time_s;			/* eq 14 */
	r->warnings = 0;
	if (r->thrust_to_weight < PREDICT_MIN_THRUST_TO_WEIGHT)
		r->warnings |= PREDICT_WARN_LOW_TW;
	if (F <= m0 * g)
		r->warnings |= PREDICT_WARN_STICKS;
}

static int no_liftoff(double F, double m, double g, struct ad_error *err)
{
	return ad_error_set(err, AD_ERR_NUMERIC,
			    "no liftoff: average thrust %.4g N does not exceed the weight "
			    "%.4g N of the average boost mass %.4g kg (F <= m g)",
			    F, m * g, m);
}

int predict_closed_form(const struct predict_input *in, struct predict_result *r,
			struct ad_error *err)
{
	double m, m_b, m0, k;
	int rc = predict_check_input(in, 1, &m, &m_b, &m0, &k, err);

	if (rc)
		return rc;
	if (in->thrust_n <= m * in->g_mps2)
		return no_liftoff(in->thrust_n, m, in->g_mps2, err);
	closed_form(in->thrust_n, in->burn_time_s, m, m_b, m0, k, in->g_mps2, r);
	return 0;
}

void predict_state_at(const struct predict_input *in, const struct predict_result *r,
		      double t, double *alt, double *vel)
{
	double g = in->g_mps2, k = r->k_kg_per_m, m_b = r->burnout_mass_kg;
	double w = sqrt(g * k / m_b);

	if (t <= 0.0) {
		*alt = 0.0;
		*vel = 0.0;
	} else if (t <= in->burn_time_s) {
		double x = r->boost_rate_per_s * t;
		*vel = r->boost_terminal_mps * tanh(x);				/* eq 6 */
		*alt = r->avg_boost_mass_kg / k * lncosh(x);			/* eq 8 */
	} else if (t <= r->time_to_apogee_s) {
		double c = w * (r->time_to_apogee_s - t);
		*vel = r->coast_terminal_mps * tan(c);				/* eq 15 */
		*alt = r->burnout_altitude_m +
		       m_b / k * log(cos(c) / cos(w * r->coast_time_s));	/* eq 16 */
	} else {
		/* after apogee: fall from rest against drag, m_b dv/dt = -m_b g + k v^2 */
		double x = w * (t - r->time_to_apogee_s);
		*vel = -r->coast_terminal_mps * tanh(x);
		*alt = r->apogee_m - m_b / k * lncosh(x);
		if (*alt < 0.0)
			*alt = 0.0;
	}
}

static int cmp_double(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;
	return (x > y) - (x < y);
}

int predict_parse_delays(const char *text, double *delays_s, size_t max)
{
	static const char seps[] = "-,/ ";
	char buf[128], *p;
	size_t n = 0;

	if (!text)
		return 0;
	if (strlen(text) >= sizeof(buf))
		return AD_ERR_FORMAT;
	ad_strlcpy(buf, text, sizeof(buf));
	p = ad_strtrim(buf);
	if (*p == '\0' || ((p[0] == 'P' || p[0] == 'p') && p[1] == '\0'))
		return 0;
	for (;;) {
		size_t len = strcspn(p, seps);
		char save;
		double v;

		if (len == 0)
			return AD_ERR_FORMAT;	/* empty item: "5--10", "-5", "5-" */
		save = p[len];
		p[len] = '\0';
		if ((p[0] == 'P' || p[0] == 'p') && p[1] == '\0') {
			/* "0-P": plugged is no delay to choose */
		} else {
			if (ad_parse_double(p, &v) != 0 || v < 0.0 || v > 1000.0)
				return AD_ERR_FORMAT;
			if (v > 0.0) {	/* "0" means plugged in RASP files */
				if (n >= max)
					return AD_ERR_FORMAT;
				delays_s[n++] = v;
			}
		}
		if (save == '\0')
			break;
		p += len + 1;
	}
	qsort(delays_s, n, sizeof(*delays_s), cmp_double);
	return (int)n;
}

int predict_nearest_delay(const struct predict_input *in, const struct predict_result *r,
			  const double *delays_s, size_t n, double *delay_s,
			  double *deploy_alt, double *deploy_vel)
{
	size_t best = 0;

	if (n == 0)
		return AD_ERR_NOTFOUND;
	for (size_t i = 1; i < n; i++)
		if (fabs(delays_s[i] - r->coast_time_s) < fabs(delays_s[best] - r->coast_time_s))
			best = i;
	*delay_s = delays_s[best];
	/* a motor's delay runs from burnout */
	predict_state_at(in, r, in->burn_time_s + delays_s[best], deploy_alt, deploy_vel);
	return (int)best;
}

/* ---- Cd from tracked apogees ---- */

struct cd_ctx {
	double F, t_b, m, m_b, m0, g, kcoef, target;	/* k = kcoef * Cd */
};

static double apogee_of_cd(double cd, void *p)
{
	const struct cd_ctx *c = p;
	struct predict_result r;

	closed_form(c->F, c->t_b, c->m, c->m_b, c->m0, c->kcoef * cd, c->g, &r);
	return r.apogee_m - c->target;
}

/* Apogee without drag: the limit k -> 0 of eqs 6, 8, 17. */
static double vacuum_apogee(const struct cd_ctx *c)
{
	double acc = c->F / c->m - c->g;
	double vb = acc * c->t_b;

	return 0.5 * acc * c->t_b * c->t_b + vb * vb / (2.0 * c->g);
}

static int cd_ctx_init(const struct predict_input *in, double apogee_m, struct cd_ctx *c,
		       struct ad_error *err)
{
	struct predict_input tmp = *in;
	double k;
	int rc;

	if (in->k_kg_per_m != 0.0)
		return ad_error_set(err, AD_ERR_ARG,
				    "a fixed k cannot be fitted through Cd: give diameter and density");
	tmp.cd = 1.0;	/* the fitted value; only its positivity is checked here */
	rc = predict_check_input(&tmp, 1, &c->m, &c->m_b, &c->m0, &k, err);
	if (rc)
		return rc;
	if (!finite_pos(apogee_m))
		return ad_error_set(err, AD_ERR_RANGE, "tracked apogee must be > 0 m, got %g",
				    apogee_m);
	if (in->thrust_n <= c->m * in->g_mps2)
		return no_liftoff(in->thrust_n, c->m, in->g_mps2, err);
	c->F = in->thrust_n;
	c->t_b = in->burn_time_s;
	c->g = in->g_mps2;
	c->kcoef = predict_drag_k(in->rho_kg_m3, 1.0, in->diameter_m);
	c->target = apogee_m;
	return 0;
}

/* Root of apogee(Cd) = target with c already set up. */
static int fit_cd_ctx(struct cd_ctx *c, double *cd, struct ad_error *err)
{
	double lo = 1e-9, hi = 1.0, vac = vacuum_apogee(c);
	gsl_function fn = { apogee_of_cd, c };
	gsl_root_fsolver *s;
	int status, iter = 0;

	if (c->target >= vac || apogee_of_cd(lo, c) <= 0.0)
		return ad_error_set(err, AD_ERR_NUMERIC,
				    "tracked apogee %.1f m is not reachable: even without drag "
				    "this motor and mass reach only %.1f m", c->target, vac);
	while (apogee_of_cd(hi, c) > 0.0) {
		lo = hi;
		hi *= 2.0;
		if (hi > 1e6)
			return ad_error_set(err, AD_ERR_NUMERIC,
					    "tracked apogee %.3g m needs a drag coefficient above 1e6",
					    c->target);
	}
	gsl_quiet();
	s = gsl_root_fsolver_alloc(gsl_root_fsolver_brent);
	if (!s)
		return ad_error_set(err, AD_ERR_NOMEM, "out of memory");
	gsl_root_fsolver_set(s, &fn, lo, hi);
	do {
		status = gsl_root_fsolver_iterate(s);
		if (status)
			break;
		lo = gsl_root_fsolver_x_lower(s);
		hi = gsl_root_fsolver_x_upper(s);
		status = gsl_root_test_interval(lo, hi, 0.0, 1e-13);
	} while (status == GSL_CONTINUE && ++iter < 200);
	*cd = gsl_root_fsolver_root(s);
	gsl_root_fsolver_free(s);
	if (status != GSL_SUCCESS)
		return ad_error_set(err, AD_ERR_NUMERIC, "Cd root finding did not converge (%s)",
				    gsl_strerror(status));
	return 0;
}

int predict_fit_cd(const struct predict_input *in, double apogee_m, double *cd,
		   struct ad_error *err)
{
	struct cd_ctx c;
	int rc = cd_ctx_init(in, apogee_m, &c, err);

	return rc ? rc : fit_cd_ctx(&c, cd, err);
}

struct ls_ctx {
	struct cd_ctx *c;
	const double *w;
	size_t n;
};

static double ls_sum(double cd, void *p)
{
	const struct ls_ctx *l = p;
	double s = 0.0;

	for (size_t i = 0; i < l->n; i++) {
		double r = apogee_of_cd(cd, &l->c[i]);
		s += l->w[i] * r * r;
	}
	return s;
}

/*
 * Each flight's own Cd (its apogee matched exactly) and their spread;
 * the weights 1/sigma^2 when every flight gives its tracking error, else
 * 1. Fills fit's n, cd_min/max/mean/stddev.
 */
static int fit_each_flight(const struct predict_flight *flights, size_t n, struct cd_ctx *c,
			   double *cds, double *w, int *weighted, struct predict_cd_fit *fit,
			   struct ad_error *err)
{
	int rc;

	*weighted = 1;
	for (size_t i = 0; i < n; i++) {
		rc = cd_ctx_init(&flights[i].in, flights[i].apogee_m, &c[i], err);
		if (!rc)
			rc = fit_cd_ctx(&c[i], &cds[i], err);
		if (rc) {
			ad_error_prefix(err, "flight %zu (tracked %.1f m)", i + 1,
					flights[i].apogee_m);
			return rc;
		}
		if (!(flights[i].sigma_m > 0.0))
			*weighted = 0;
	}
	for (size_t i = 0; i < n; i++)
		w[i] = *weighted ? 1.0 / (flights[i].sigma_m * flights[i].sigma_m) : 1.0;
	fit->n = n;
	fit->cd_min = fit->cd_max = cds[0];
	for (size_t i = 0; i < n; i++) {
		fit->cd_min = fmin(fit->cd_min, cds[i]);
		fit->cd_max = fmax(fit->cd_max, cds[i]);
		fit->cd_mean += cds[i] / (double)n;
	}
	if (n >= 2) {
		double s = 0.0;
		for (size_t i = 0; i < n; i++)
			s += (cds[i] - fit->cd_mean) * (cds[i] - fit->cd_mean);
		fit->cd_stddev = sqrt(s / (double)(n - 1));
	}
	return 0;
}

/*
 * The least-squares Cd of all flights, within [cd_min, cd_max] (every
 * residual falls with Cd, so the minimum is strictly inside): a scan
 * gives Brent a valid bracket. *best starts at the first flight's Cd.
 */
static int least_squares_cd(struct ls_ctx *l, const struct predict_cd_fit *fit, double *best,
			    struct ad_error *err)
{
	enum { SCAN = 16 };
	double lo = fit->cd_min, hi = fit->cd_max, step = (hi - lo) / SCAN;
	double fbest = INFINITY;
	int ib = 0, iter = 0, status;
	gsl_function fn = { ls_sum, l };
	gsl_min_fminimizer *m;

	if (!(fit->cd_max > fit->cd_min))
		return 0;
	for (int i = 0; i <= SCAN; i++) {
		double f = ls_sum(lo + i * step, l);
		if (f < fbest) {
			fbest = f;
			ib = i;
		}
	}
	*best = lo + ib * step;
	if (ib == 0 || ib == SCAN)
		return 0;
	double a = lo + (ib - 1) * step, b = lo + (ib + 1) * step;
	gsl_quiet();
	m = gsl_min_fminimizer_alloc(gsl_min_fminimizer_brent);
	if (!m)
		return ad_error_set(err, AD_ERR_NOMEM, "out of memory");
	/*
	 * A minimum is located to about sqrt(DBL_EPSILON) relative (the sum
	 * is flat there), so stop at 1e-9.
	 */
	status = gsl_min_fminimizer_set(m, &fn, *best, a, b);
	while (status == GSL_SUCCESS) {
		status = gsl_min_fminimizer_iterate(m);
		if (status)
			break;
		*best = gsl_min_fminimizer_x_minimum(m);
		status = gsl_min_test_interval(gsl_min_fminimizer_x_lower(m),
					       gsl_min_fminimizer_x_upper(m), 0.0, 1e-9);
		if (status == GSL_SUCCESS || ++iter >= 200)
			break;
		status = GSL_SUCCESS;
	}
	gsl_min_fminimizer_free(m);
	return 0;
}

/* Residuals at best, and the Jacobian dy_i/dCd by central differences: rms and stderr. */
static void cd_fit_errors(const struct ls_ctx *l, double best, int weighted,
			  struct predict_cd_fit *fit)
{
	double ssr = 0.0, sw = 0.0, sjj = 0.0, h = 1e-6 * best;
	size_t n = l->n;

	for (size_t i = 0; i < n; i++) {
		double r = apogee_of_cd(best, &l->c[i]);
		double jac = (apogee_of_cd(best + h, &l->c[i]) -
			      apogee_of_cd(best - h, &l->c[i])) / (2.0 * h);
		ssr += r * r;
		sw += l->w[i] * r * r;
		sjj += l->w[i] * jac * jac;
	}
	fit->rms_residual_m = sqrt(ssr / (double)n);
	if (n >= 2 && sjj > 0.0)
		fit->cd_stderr = sqrt(sw / (double)(n - 1) / sjj);
	else if (weighted && sjj > 0.0)
		fit->cd_stderr = 1.0 / sqrt(sjj);	/* one flight: from its tracking error */
}

int predict_fit_cd_flights(const struct predict_flight *flights, size_t n,
			   struct predict_cd_fit *fit, double *per_flight_cd,
			   struct ad_error *err)
{
	struct cd_ctx *c = NULL;
	double *w = NULL, *cds = NULL, best;
	struct ls_ctx l;
	int rc = 0, weighted = 1;

	memset(fit, 0, sizeof(*fit));
	if (n == 0)
		return ad_error_set(err, AD_ERR_NOTFOUND, "no tracked flights to fit Cd to");
	c = calloc(n, sizeof(*c));
	w = calloc(n, sizeof(*w));
	cds = calloc(n, sizeof(*cds));
	if (!c || !w || !cds) {
		rc = ad_error_set(err, AD_ERR_NOMEM, "out of memory");
		goto out;
	}
	if ((rc = fit_each_flight(flights, n, c, cds, w, &weighted, fit, err)))
		goto out;
	l.c = c;
	l.w = w;
	l.n = n;
	best = cds[0];
	if ((rc = least_squares_cd(&l, fit, &best, err)))
		goto out;
	fit->cd = best;
	cd_fit_errors(&l, best, weighted, fit);
	if (per_flight_cd)
		memcpy(per_flight_cd, cds, n * sizeof(*cds));
out:
	free(c);
	free(w);
	free(cds);
	return rc;
}

/* ---- optimum empty mass ---- */

struct mass_ctx {
	const struct predict_input *in;
	double k;
};

static double neg_apogee_of_mass(double me, void *p)
{
	const struct mass_ctx *c = p;
	const struct predict_input *in = c->in;
	double m0 = me + in->motor_mass_kg;
	double m = m0 - 0.5 * in->prop_mass_kg, m_b = m0 - in->prop_mass_kg;
	struct predict_result r;

	if (in->thrust_n <= m * in->g_mps2)
		return 0.0;	/* no liftoff: apogee 0 */
	closed_form(in->thrust_n, in->burn_time_s, m, m_b, m0, c->k, in->g_mps2, &r);
	return -r.apogee_m;
}

int predict_optimum_mass(const struct predict_input *in, double *empty_mass_kg,
			 double *apogee_m, int *at_bound, struct ad_error *err)
{
	enum { SCAN = 200 };
	struct predict_input tmp = *in;
	double m, m_b, m0, k, me_max, step, fbest = INFINITY, best = 0.0;
	struct mass_ctx c;
	gsl_function fn = { neg_apogee_of_mass, &c };
	int rc, ib = 0;

	tmp.empty_mass_kg = 0.0;
	rc = predict_check_input(&tmp, 1, &m, &m_b, &m0, &k, err);
	if (rc)
		return rc;
	me_max = in->thrust_n / in->g_mps2 - in->motor_mass_kg + 0.5 * in->prop_mass_kg;
	if (me_max <= 0.0)
		return no_liftoff(in->thrust_n, m, in->g_mps2, err);
	c.in = in;
	c.k = k;
	*at_bound = 0;
	step = me_max / SCAN;
	for (int i = 0; i < SCAN; i++) {
		double f = neg_apogee_of_mass(i * step, &c);
		if (f < fbest) {
			fbest = f;
			ib = i;
		}
	}
	{
		double a, b, x;
		if (ib == 0) {
			/* maximum in [0, step]: halve until a point beats the ends */
			double f0 = fbest, h = step;
			for (int j = 0; j < 60; j++) {
				h *= 0.5;
				if (neg_apogee_of_mass(h, &c) < f0)
					break;
			}
			if (neg_apogee_of_mass(h, &c) >= f0) {
				*empty_mass_kg = 0.0;
				*apogee_m = -f0;
				*at_bound = 1;
				return 0;
			}
			a = 0.0;
			b = 2.0 * h;
			x = h;
			/* b may still beat x; extend to the scan point if so */
			if (neg_apogee_of_mass(b, &c) <= neg_apogee_of_mass(x, &c))
				b = step;
			while (neg_apogee_of_mass(x, &c) >= neg_apogee_of_mass(b, &c) && x < b)
				x = 0.5 * (x + b);
		} else {
			a = (ib - 1) * step;
			b = (ib + 1) * step;
			x = ib * step;
		}
		gsl_quiet();
		gsl_min_fminimizer *s = gsl_min_fminimizer_alloc(gsl_min_fminimizer_brent);
		int status, iter = 0;

		if (!s)
			return ad_error_set(err, AD_ERR_NOMEM, "out of memory");
		status = gsl_min_fminimizer_set(s, &fn, x, a, b);
		best = x;
		while (status == GSL_SUCCESS) {
			status = gsl_min_fminimizer_iterate(s);
			if (status)
				break;
			best = gsl_min_fminimizer_x_minimum(s);
			/* about sqrt(DBL_EPSILON) of the mass: the apogee is flat at its top */
			status = gsl_min_test_interval(gsl_min_fminimizer_x_lower(s),
						       gsl_min_fminimizer_x_upper(s), 1e-12, 1e-8);
			if (status == GSL_SUCCESS || ++iter >= 200)
				break;
			status = GSL_SUCCESS;
		}
		gsl_min_fminimizer_free(s);
		if (status != GSL_SUCCESS && iter < 200)
			return ad_error_set(err, AD_ERR_NUMERIC,
					    "optimum mass search failed (%s)", gsl_strerror(status));
	}
	*empty_mass_kg = best;
	*apogee_m = -neg_apogee_of_mass(best, &c);
	return 0;
}

/* ---- Caporaso 1968 (docs/predict.md) ---- */

int predict_caporaso(double F, double m, double m_b, double k, double t_b, double g,
		     struct predict_caporaso *out, struct ad_error *err)
{
	double w, root;

	if (!finite_pos(F) || !finite_pos(m) || !finite_pos(m_b) || !finite_pos(k) ||
	    !finite_pos(t_b) || !finite_pos(g))
		return ad_error_set(err, AD_ERR_RANGE,
				    "Caporaso's approximation needs thrust, masses, k, burn time "
				    "and g all > 0");
	if (m_b > m)
		return ad_error_set(err, AD_ERR_RANGE,
				    "burnout mass %g exceeds the average mass %g", m_b, m);
	w = F - m * g;
	if (w <= 0.0)
		return no_liftoff(F, m, g, err);
	root = sqrt(m * m + k * t_b * t_b * w);
	out->burnout_velocity = t_b * w / root;
	out->burnout_altitude = (root - m) / k;
	out->coast_height = m_b / (2.0 * k) *
			    log1p(k * out->burnout_velocity * out->burnout_velocity / (m_b * g));
	out->coast_time_s = sqrt(m_b / (g * k)) * atan(sqrt(k / (m_b * g)) * out->burnout_velocity);
	out->apogee = out->burnout_altitude + out->coast_height;
	return 0;
}

/* ---- a thrust curve reduced to the closed form's motor ---- */

/*
 * The window and impulses are the curve module's (curve_stats,
 * analysis/curve.h), the ones `aerodaq thrust` reports, on the curve with
 * its implied (0,0) start.
 */
int predict_curve_average(const double *t_s, const double *f_n, size_t n,
			  double *average_thrust_n, double *burn_time_s,
			  double *window_impulse_ns, double *total_impulse_ns,
			  struct ad_error *err)
{
	double *x = NULL, *y = NULL, peak = 0.0, t_on, t_off, win, imp;
	struct curve_stats st;
	size_t m = n + 1;
	int rc = 0;

	if (n == 0)
		return ad_error_set(err, AD_ERR_FORMAT, "the thrust curve has no points");
	x = malloc(m * sizeof(*x));
	y = malloc(m * sizeof(*y));
	if (!x || !y) {
		rc = ad_error_set(err, AD_ERR_NOMEM, "out of memory");
		goto out;
	}
	x[0] = 0.0;
	y[0] = 0.0;
	for (size_t i = 0; i < n; i++) {
		if (!isfinite(t_s[i]) || !isfinite(f_n[i]) || f_n[i] < 0.0 || t_s[i] <= x[i]) {
			rc = ad_error_set(err, AD_ERR_FORMAT,
					  "thrust curve point %zu (t %g s, F %g N): times must "
					  "increase from 0 and thrust be >= 0", i + 1, t_s[i], f_n[i]);
			goto out;
		}
		x[i + 1] = t_s[i];
		y[i + 1] = f_n[i];
		peak = fmax(peak, f_n[i]);
	}
	/* the curve module's numbers of a motor curve (analysis/curve.h) */
	if (!(peak > 0.0) || curve_stats(x, y, m, 1, &st, NULL) != 0) {
		rc = ad_error_set(err, AD_ERR_FORMAT, "the thrust curve has no thrust");
		goto out;
	}
	t_on = st.w.ignition_s;
	t_off = st.w.burnout_s;
	win = st.w.window_impulse_ns;
	imp = st.total_impulse_ns;
	if (average_thrust_n)
		*average_thrust_n = win / (t_off - t_on);
	if (burn_time_s)
		*burn_time_s = t_off - t_on;
	if (window_impulse_ns)
		*window_impulse_ns = win;
	if (total_impulse_ns)
		*total_impulse_ns = imp;
out:
	free(x);
	free(y);
	return rc;
}

/* ---- dynamic stability ---- */

int predict_stability_at(const struct predict_stability_vehicle *v, double speed_mps,
			 double rho_kg_m3, double mass_flow_kg_s,
			 struct predict_stability_point *p, struct ad_error *err)
{
	double q_over_v;

	if (!finite_pos(v->inertia_kgm2))
		return ad_error_set(err, AD_ERR_RANGE, "I_L must be > 0 kg m^2, got %g",
				    v->inertia_kgm2);
	if (!isfinite(v->k1_m3) || !isfinite(v->k2_m4))
		return ad_error_set(err, AD_ERR_RANGE, "K1 and K2 must be finite");
	if (!finite_nonneg(speed_mps) || !finite_pos(rho_kg_m3) || !finite_nonneg(mass_flow_kg_s))
		return ad_error_set(err, AD_ERR_RANGE,
				    "stability point needs speed >= 0, density > 0, mass flow >= 0");
	memset(p, 0, sizeof(*p));
	p->speed_mps = speed_mps;
	p->rho_kg_m3 = rho_kg_m3;
	p->mass_flow_kg_s = mass_flow_kg_s;
	q_over_v = 0.5 * rho_kg_m3 * speed_mps;
	p->c1_nm_per_rad = v->k1_m3 * q_over_v * speed_mps;		/* C1 = K1 1/2 rho V^2 */
	/* jet damping mdot (L_ne - W)^2 (Mandell; docs/stability.md) */
	if (v->nozzle_to_cg_m > 0.0)
		p->c2_jet_nms_per_rad = mass_flow_kg_s * v->nozzle_to_cg_m * v->nozzle_to_cg_m;
	p->c2_nms_per_rad = v->k2_m4 * q_over_v + p->c2_jet_nms_per_rad;
	if (p->c1_nm_per_rad <= 0.0) {
		p->band = PREDICT_BAND_UNSTABLE;
		return 0;
	}
	p->natural_freq_rad_s = sqrt(p->c1_nm_per_rad / v->inertia_kgm2);
	p->natural_freq_hz = p->natural_freq_rad_s / (2.0 * AD_PI);
	p->damping_ratio = p->c2_nms_per_rad / (2.0 * sqrt(p->c1_nm_per_rad * v->inertia_kgm2));
	/* OpenRocket's dynamic-stability bands (docs/stability.md) */
	if (p->damping_ratio <= 0.0)
		p->band = PREDICT_BAND_DIVERGENT;
	else if (p->damping_ratio < 0.02)
		p->band = PREDICT_BAND_SEVERE;
	else if (p->damping_ratio < 0.05)
		p->band = PREDICT_BAND_MARGINAL;
	else if (p->damping_ratio <= 1.0)
		p->band = PREDICT_BAND_OK;
	else
		p->band = PREDICT_BAND_OVERDAMPED;
	return 0;
}

const char *predict_band_name(int band)
{
	static const char *const names[] = {
		"unstable", "divergent", "severely underdamped", "marginal", "ok", "overdamped",
	};

	if (band < 0 || band >= (int)AD_ARRAY_SIZE(names))
		return "?";
	return names[band];
}

int predict_guide_exit(const struct predict_input *in, const struct predict_result *r,
		       double guide_length_m, double *time_s, double *speed_mps,
		       struct ad_error *err)
{
	double x;

	if (!finite_pos(guide_length_m) || guide_length_m >= r->burnout_altitude_m)
		return ad_error_set(err, AD_ERR_RANGE,
				    "launch guide length must be > 0 m and below the burnout "
				    "altitude %.1f m, got %g", r->burnout_altitude_m, guide_length_m);
	/* eq 8 inverted: cosh(a t) = exp(L k / m) */
	x = acosh(exp(guide_length_m * r->k_kg_per_m / r->avg_boost_mass_kg));
	*time_s = x / r->boost_rate_per_s;
	*speed_mps = r->boost_terminal_mps * tanh(x);
	(void)in;
	return 0;
}
