/*
 * predict_numeric.c - the flight integrated numerically (predict.h,
 * predict_numeric): thrust curve knot by knot with burning mass and the
 * density falling with altitude (eq 19's fit), GSL's odeiv2 (rk8pd), the
 * velocity peak and the apogee located exactly. See docs/predict.md.
 */
#include "analysis/predict.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_odeiv2.h>

#include "analysis/predict_check.h"

/* ---- numerical integration ---- */

void predict_numeric_options_init(struct predict_numeric_options *o)
{
	memset(o, 0, sizeof(*o));
	o->thrust_model = PREDICT_THRUST_CURVE;
}

void predict_numeric_result_free(struct predict_numeric_result *r)
{
	free(r->sample_t_s);
	free(r->sample_alt_m);
	free(r->sample_vel_mps);
	r->sample_t_s = r->sample_alt_m = r->sample_vel_mps = NULL;
	r->n_samples = 0;
}

struct ode_ctx {
	/* knots including the implied (0, 0) start; cumulative impulse */
	double *t, *f, *imp;
	size_t n;		/* knots */
	size_t seg;		/* current segment [t[seg], t[seg+1]] */
	double t_burn, imp_total;
	double m0, m_avg, m_b, m_prop, k_pad, g;
	int constant_mass, constant_density;
	int coasting;
};

/* Thrust and mass at time t within the current segment (or coast). */
static void thrust_mass(const struct ode_ctx *c, double t, double *F, double *m)
{
	if (c->coasting || t >= c->t_burn) {
		*F = 0.0;
		*m = c->m_b;
		return;
	}
	size_t s = c->seg;
	double dt = c->t[s + 1] - c->t[s], u = t - c->t[s];
	double slope = (c->f[s + 1] - c->f[s]) / dt;

	*F = c->f[s] + slope * u;
	if (c->constant_mass) {
		*m = c->m_avg;
	} else {
		/* burned impulse: trapezoid area from the knot, exact for a linear segment */
		double imp = c->imp[s] + c->f[s] * u + 0.5 * slope * u * u;
		*m = c->m0 - c->m_prop * imp / c->imp_total;
	}
}

static double accel(const struct ode_ctx *c, double t, double y, double v)
{
	double F, m, k = c->k_pad;

	thrust_mass(c, t, &F, &m);
	if (!c->constant_density)
		k *= exp(-y / PREDICT_DENSITY_SCALE_M);	/* rho falls as eq 19's fit */
	return (F - m * c->g - k * v * fabs(v)) / m;
}

static int ode_rhs(double t, const double y[], double dydt[], void *p)
{
	dydt[0] = y[1];
	dydt[1] = accel(p, t, y[0], y[1]);
	return GSL_SUCCESS;
}

/* With u = v_start - v as independent variable: dt/du = -1/a, dy/du = -v/a. */
struct apo_ctx {
	struct ode_ctx *c;
	double v_start;
};

static int apo_rhs(double u, const double s[], double dsdu[], void *p)
{
	struct apo_ctx *a = p;
	double v = a->v_start - u;
	double acc = accel(a->c, s[0], s[1], v);	/* s = (t, y) */

	if (acc >= 0.0)
		return GSL_EBADFUNC;
	dsdu[0] = -1.0 / acc;
	dsdu[1] = -v / acc;
	return GSL_SUCCESS;
}

static int record(struct predict_numeric_result *r, size_t *cap, double t, double y, double v)
{
	if (r->n_samples == *cap) {
		size_t nc = *cap ? 2 * *cap : 256;
		double *a = realloc(r->sample_t_s, nc * sizeof(double));
		if (!a)
			return -1;
		r->sample_t_s = a;
		a = realloc(r->sample_alt_m, nc * sizeof(double));
		if (!a)
			return -1;
		r->sample_alt_m = a;
		a = realloc(r->sample_vel_mps, nc * sizeof(double));
		if (!a)
			return -1;
		r->sample_vel_mps = a;
		*cap = nc;
	}
	r->sample_t_s[r->n_samples] = t;
	r->sample_alt_m[r->n_samples] = y;
	r->sample_vel_mps[r->n_samples] = v;
	r->n_samples++;
	return 0;
}

/* F(t) - m(t) g on the segment seg (for the liftoff search). */
static double net_on_pad(struct ode_ctx *c, size_t seg, double t)
{
	double F, m;

	c->seg = seg;
	thrust_mass(c, t, &F, &m);
	return F - m * c->g;
}

/*
 * The thrust knots: (0, F) .. (t_b, F) for constant thrust, (0, 0) and
 * the curve otherwise, with the impulse burned up to each knot.
 */
static int ode_knots(const struct predict_input *in, const struct predict_numeric_options *o,
		     struct ode_ctx *c, struct ad_error *err)
{
	if (o->thrust_model == PREDICT_THRUST_CONSTANT) {
		c->n = 2;
	} else if (o->thrust_model == PREDICT_THRUST_CURVE) {
		if (!o->curve_t_s || !o->curve_f_n || o->curve_n < 1)
			return ad_error_set(err, AD_ERR_ARG, "no thrust curve given");
		c->n = o->curve_n + 1;
	} else {
		return ad_error_set(err, AD_ERR_ARG, "unknown thrust model %d", o->thrust_model);
	}
	c->t = malloc(c->n * sizeof(double));
	c->f = malloc(c->n * sizeof(double));
	c->imp = malloc(c->n * sizeof(double));
	if (!c->t || !c->f || !c->imp)
		return ad_error_set(err, AD_ERR_NOMEM, "out of memory");
	if (o->thrust_model == PREDICT_THRUST_CONSTANT) {
		c->t[0] = 0.0;
		c->f[0] = in->thrust_n;
		c->t[1] = in->burn_time_s;
		c->f[1] = in->thrust_n;
	} else {
		c->t[0] = 0.0;
		c->f[0] = 0.0;
		for (size_t i = 0; i < o->curve_n; i++) {
			double ti = o->curve_t_s[i], fi = o->curve_f_n[i];
			if (!isfinite(ti) || !isfinite(fi) || fi < 0.0 || ti <= c->t[i])
				return ad_error_set(err, AD_ERR_FORMAT,
						    "thrust curve point %zu (t %g s, F %g N): times must "
						    "increase from 0 and thrust be >= 0", i + 1, ti, fi);
			c->t[i + 1] = ti;
			c->f[i + 1] = fi;
		}
	}
	c->imp[0] = 0.0;
	for (size_t i = 1; i < c->n; i++)
		c->imp[i] = c->imp[i - 1] + 0.5 * (c->f[i] + c->f[i - 1]) * (c->t[i] - c->t[i - 1]);
	c->imp_total = c->imp[c->n - 1];
	c->t_burn = c->t[c->n - 1];
	if (!(c->imp_total > 0.0))
		return ad_error_set(err, AD_ERR_RANGE, "the thrust curve has no impulse");
	return 0;
}

/* Liftoff: the first instant thrust exceeds the weight, and its segment. */
static int find_liftoff(struct ode_ctx *c, double *t_lift, size_t *lift_seg,
			struct ad_error *err)
{
	*t_lift = -1.0;
	for (size_t s = 0; s + 1 < c->n && *t_lift < 0.0; s++) {
		double a = c->t[s], b = c->t[s + 1];
		if (net_on_pad(c, s, a) > 0.0) {
			*t_lift = a;
			*lift_seg = s;
		} else if (net_on_pad(c, s, b) > 0.0) {
			for (int i = 0; i < 100 && b - a > 1e-15 * c->t_burn; i++) {
				double mid = 0.5 * (a + b);
				if (net_on_pad(c, s, mid) > 0.0)
					b = mid;
				else
					a = mid;
			}
			*t_lift = b;
			*lift_seg = s;
		}
	}
	if (*t_lift < 0.0) {
		double fmax = 0.0;
		for (size_t i = 0; i < c->n; i++)
			fmax = fmax > c->f[i] ? fmax : c->f[i];
		return ad_error_set(err, AD_ERR_NUMERIC,
				    "no liftoff: the thrust (peak %.4g N) never exceeds the weight "
				    "(launch mass %.4g kg, %.4g N)", fmax, c->m0, c->m0 * c->g);
	}
	return 0;
}

/* The integration of one flight: the ODE, GSL's stepper and where it is. */
struct ode_run {
	struct ode_ctx c;
	gsl_odeiv2_system sys;
	gsl_odeiv2_step *step;
	gsl_odeiv2_control *ctl;
	gsl_odeiv2_evolve *ev;
	double t, y[2], tol;
	int record_steps;
	size_t cap;			/* of the recorded samples */
	struct predict_numeric_result *r;
};

/* Records the state when asked to (record_steps). */
static int ode_record(struct ode_run *o, double t, double y, double v, struct ad_error *err)
{
	if (o->record_steps && record(o->r, &o->cap, t, y, v))
		return ad_error_set(err, AD_ERR_NOMEM, "out of memory");
	return 0;
}

static void max_velocity(struct predict_numeric_result *r, double t, const double y[2])
{
	if (y[1] > r->max_velocity_mps) {
		r->max_velocity_mps = y[1];
		r->max_velocity_time_s = t;
		r->max_velocity_altitude_m = y[0];
	}
}

/*
 * The velocity peaked inside the step from (t_prev, yp) to o->t: bisect
 * the time where the acceleration is 0, integrating afresh from t_prev
 * to each midpoint, and keep the largest velocity met.
 */
static int locate_peak_velocity(struct ode_run *o, double t_prev, const double yp[2],
				struct ad_error *err)
{
	double lo = t_prev, hi = o->t, ym[2];

	for (int i = 0; i < 60 && hi - lo > 1e-13 * (1.0 + o->t); i++) {
		double mid = 0.5 * (lo + hi), tm = t_prev, hh = (mid - t_prev) / 4;
		gsl_odeiv2_evolve *e2 = gsl_odeiv2_evolve_alloc(2);
		if (!e2)
			return ad_error_set(err, AD_ERR_NOMEM, "out of memory");
		memcpy(ym, yp, sizeof(ym));
		while (tm < mid && gsl_odeiv2_evolve_apply(e2, o->ctl, o->step, &o->sys, &tm,
							   mid, &hh, ym) == GSL_SUCCESS)
			;
		gsl_odeiv2_evolve_free(e2);
		if (accel(&o->c, mid, ym[0], ym[1]) > 0.0)
			lo = mid;
		else
			hi = mid;
		max_velocity(o->r, mid, ym);
	}
	gsl_odeiv2_step_reset(o->step);
	return 0;
}

/* The boost from liftoff, knot by knot (the thrust is smooth between knots). */
static int integrate_boost(struct ode_run *o, double t_lift, size_t lift_seg,
			   struct ad_error *err)
{
	struct ode_ctx *c = &o->c;
	int rc;

	for (size_t s = lift_seg; s + 1 < c->n; s++) {
		double t1 = c->t[s + 1], h = (t1 - o->t) / 8.0;
		c->seg = s;
		gsl_odeiv2_evolve_reset(o->ev);
		gsl_odeiv2_step_reset(o->step);
		while (o->t < t1) {
			double t_prev = o->t, yp[2] = { o->y[0], o->y[1] };
			double a_prev = accel(c, o->t, o->y[0], o->y[1]);
			int st = gsl_odeiv2_evolve_apply(o->ev, o->ctl, o->step, &o->sys, &o->t, t1,
							 &h, o->y);
			if (st != GSL_SUCCESS)
				return ad_error_set(err, AD_ERR_NUMERIC,
						    "integration failed at t = %g s (%s)", o->t,
						    gsl_strerror(st));
			if (o->y[1] <= 0.0 && o->t > t_lift)
				return ad_error_set(err, AD_ERR_NUMERIC,
						    "the rocket stops climbing during the burn (t = %.3g s): "
						    "thrust too low for this mass", o->t);
			max_velocity(o->r, o->t, o->y);
			/* a peak inside the step: bisect the time where a = 0 */
			if (a_prev > 0.0 && accel(c, o->t, o->y[0], o->y[1]) < 0.0 &&
			    (rc = locate_peak_velocity(o, t_prev, yp, err)) < 0)
				return rc;
			if ((rc = ode_record(o, o->t, o->y[0], o->y[1], err)) < 0)
				return rc;
		}
	}
	return 0;
}

/*
 * The coast until the velocity changes sign; apogee in the last step by
 * integrating (t, y) over u = v(tp) - v in [0, v(tp)] (the velocity as
 * the independent variable: exact to the tolerance at v = 0).
 */
static int integrate_coast(struct ode_run *o, struct ad_error *err)
{
	double h = 0.1, t_end = o->t + 1e5;
	int rc;

	o->c.coasting = 1;
	gsl_odeiv2_evolve_reset(o->ev);
	gsl_odeiv2_step_reset(o->step);
	for (;;) {
		double tp = o->t, yp[2] = { o->y[0], o->y[1] };
		int st = gsl_odeiv2_evolve_apply(o->ev, o->ctl, o->step, &o->sys, &o->t, t_end, &h,
						 o->y);
		if (st != GSL_SUCCESS || o->t >= t_end)
			return ad_error_set(err, AD_ERR_NUMERIC, "coast integration failed (%s)",
					    gsl_strerror(st));
		if (o->y[1] > 0.0) {
			if ((rc = ode_record(o, o->t, o->y[0], o->y[1], err)) < 0)
				return rc;
			continue;
		}
		struct apo_ctx a = { &o->c, yp[1] };
		gsl_odeiv2_system as = { apo_rhs, NULL, 2, &a };
		gsl_odeiv2_driver *d = gsl_odeiv2_driver_alloc_y_new(
			&as, gsl_odeiv2_step_rk8pd, yp[1] / 8.0, 1e-12, o->tol);
		double u = 0.0, s2[2] = { tp, yp[0] };
		if (!d)
			return ad_error_set(err, AD_ERR_NOMEM, "out of memory");
		st = gsl_odeiv2_driver_apply(d, &u, yp[1], s2);
		gsl_odeiv2_driver_free(d);
		if (st != GSL_SUCCESS)
			return ad_error_set(err, AD_ERR_NUMERIC, "apogee location failed (%s)",
					    gsl_strerror(st));
		o->r->time_to_apogee_s = s2[0];
		o->r->apogee_m = s2[1];
		return 0;
	}
}

int predict_numeric(const struct predict_input *in, const struct predict_numeric_options *o,
		    struct predict_numeric_result *r, struct ad_error *err)
{
	struct ode_run run;
	struct ode_ctx *c = &run.c;
	double m_avg, m_b, m0, k, t_lift = -1.0;
	size_t lift_seg = 0;
	int rc;

	memset(r, 0, sizeof(*r));
	memset(&run, 0, sizeof(run));
	rc = predict_check_input(in, o->thrust_model == PREDICT_THRUST_CONSTANT, &m_avg, &m_b, &m0, &k,
			 err);
	if (rc)
		return rc;
	c->m0 = m0;
	c->m_avg = m_avg;
	c->m_b = m_b;
	c->m_prop = in->prop_mass_kg;
	c->k_pad = k;
	c->g = in->g_mps2;
	c->constant_mass = o->constant_mass;
	c->constant_density = o->constant_density;
	run.sys = (gsl_odeiv2_system){ ode_rhs, NULL, 2, c };
	run.tol = o->rel_tol > 0.0 ? o->rel_tol : 1e-10;
	run.record_steps = o->record_steps;
	run.r = r;

	if ((rc = ode_knots(in, o, c, err)) || (rc = find_liftoff(c, &t_lift, &lift_seg, err)))
		goto out;
	r->liftoff_time_s = t_lift;

	gsl_set_error_handler_off();	/* a library returns codes, never aborts */
	run.step = gsl_odeiv2_step_alloc(gsl_odeiv2_step_rk8pd, 2);
	run.ctl = gsl_odeiv2_control_y_new(run.tol, run.tol);	/* abs in m and m/s */
	run.ev = gsl_odeiv2_evolve_alloc(2);
	if (!run.step || !run.ctl || !run.ev) {
		rc = ad_error_set(err, AD_ERR_NOMEM, "out of memory");
		goto out;
	}
	run.t = t_lift;
	if ((rc = ode_record(&run, run.t, 0.0, 0.0, err)) ||
	    (rc = integrate_boost(&run, t_lift, lift_seg, err)))
		goto out;
	r->burnout_time_s = c->t_burn;
	r->burnout_velocity_mps = run.y[1];
	r->burnout_altitude_m = run.y[0];
	if ((rc = integrate_coast(&run, err)) ||
	    (rc = ode_record(&run, r->time_to_apogee_s, r->apogee_m, 0.0, err)))
		goto out;
out:
	if (run.ev)
		gsl_odeiv2_evolve_free(run.ev);
	if (run.ctl)
		gsl_odeiv2_control_free(run.ctl);
	if (run.step)
		gsl_odeiv2_step_free(run.step);
	free(c->t);
	free(c->f);
	free(c->imp);
	if (rc)
		predict_numeric_result_free(r);
	return rc;
}
