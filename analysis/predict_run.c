/*
 * predict_run.c - one flight prediction with everything around it
 * (predict_run.h; the equations are analysis/predict.c's, the report's
 * keys docs/predict.md).
 */
#include "analysis/predict_run.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common/util.h"

static int given(double v)
{
	return !isnan(v);
}

static void warn_add(struct predict_run_report *o, const char *fmt, ...)
	__attribute__((format(printf, 2, 3)));
static void warn_add(struct predict_run_report *o, const char *fmt, ...)
{
	va_list ap;

	if (o->n_warnings >= PREDICT_RUN_MAX_WARNINGS)
		return;
	va_start(ap, fmt);
	vsnprintf(o->warnings[o->n_warnings++], sizeof(o->warnings[0]), fmt, ap);
	va_end(ap);
}

static struct predict_run_row row(const char *label, double a, double b)
{
	struct predict_run_row r = { label, a, b, (a / b - 1.0) * 100.0 };
	return r;
}

void predict_run_input(const struct predict_run_request *q, struct predict_input *in)
{
	predict_input_init(in);
	in->thrust_n = q->motor.thrust_n;
	in->burn_time_s = q->motor.burn_time_s;
	in->motor_mass_kg = q->motor.motor_mass_kg;
	in->prop_mass_kg = q->motor.prop_mass_kg;
	in->empty_mass_kg = q->vehicle.empty_mass_kg;
	in->diameter_m = given(q->vehicle.diameter_m) ? q->vehicle.diameter_m : 0.0;
	in->cd = given(q->vehicle.cd) ? q->vehicle.cd : 0.0;
	in->k_kg_per_m = given(q->vehicle.k_kg_per_m) ? q->vehicle.k_kg_per_m : 0.0;
	in->rho_kg_m3 = q->rho_kg_m3;
	in->g_mps2 = q->g_mps2;
}

void predict_run_flight_input(const struct predict_run_motor *m,
			      const struct predict_run_vehicle *v,
			      const struct predict_run_flight *f, double site_temp_f,
			      double site_alt_m, double site_rho_kg_m3, double g_mps2,
			      struct predict_flight *out)
{
	struct predict_input *in = &out->in;
	double tf = given(f->site_temperature_c) ? f->site_temperature_c * 9.0 / 5.0 + 32.0
						 : site_temp_f;
	double h = given(f->site_altitude_m) ? f->site_altitude_m
					     : (given(site_alt_m) ? site_alt_m : 0.0);

	predict_input_init(in);
	in->thrust_n = m->thrust_n;
	in->burn_time_s = m->burn_time_s;
	in->motor_mass_kg = m->motor_mass_kg;
	in->prop_mass_kg = m->prop_mass_kg;
	in->empty_mass_kg = given(f->liftoff_mass_kg) ? f->liftoff_mass_kg - m->motor_mass_kg
						      : v->empty_mass_kg;
	in->diameter_m = given(f->diameter_m) ? f->diameter_m : v->diameter_m;
	in->g_mps2 = g_mps2;
	/* the flight's own site by eq 19; unknown parts from the command's site */
	in->rho_kg_m3 = given(site_rho_kg_m3) && !given(f->site_temperature_c) &&
					!given(f->site_altitude_m)
				? site_rho_kg_m3
				: predict_density_eq19(tf, h);
	out->apogee_m = f->apogee_m;
	out->sigma_m = given(f->apogee_error_pct) ? f->apogee_error_pct / 100.0 * f->apogee_m : 0.0;
}

/* Propellant flow at t: m_prop F(t) / I_total (mass falls with burned impulse). */
static double mass_flow_at(const struct predict_run_motor *m, double t)
{
	if (m->curve && m->curve->n > 0)
		return m->prop_mass_kg * motor_thrust_at(m->curve, t) / m->total_impulse_ns;
	return t <= m->burn_time_s ? m->prop_mass_kg / m->burn_time_s : 0.0;
}

/* Mandell's C1, C2 and zeta at guide exit, burnout and peak speed. */
static int stability_rows(const struct predict_run_request *q, struct predict_run_report *o,
			  struct ad_error *err)
{
	const struct predict_run_vehicle *v = &q->vehicle;
	const struct predict_input *in = &o->in;
	struct predict_stability_vehicle sv;
	struct predict_run_stab *rows = o->stab;
	struct ad_error e2 = AD_ERROR_INIT(ad_error_log(err));
	int n = 0, rc;

	if (!given(v->inertia_kgm2) || !given(v->k1_m3) || !given(v->k2_m4))
		return 0;
	sv.inertia_kgm2 = v->inertia_kgm2;
	sv.k1_m3 = v->k1_m3;
	sv.k2_m4 = v->k2_m4;
	sv.nozzle_to_cg_m = given(v->nozzle_cg_m) ? v->nozzle_cg_m : 0.0;
	if (given(v->guide_length_m)) {
		double t, s;
		if (predict_guide_exit(in, &o->r, v->guide_length_m, &t, &s, &e2) == 0) {
			rows[n] = (struct predict_run_stab){ .where = "guide exit", .time_s = t,
							     .altitude_m = v->guide_length_m };
			if ((rc = predict_stability_at(&sv, s, in->rho_kg_m3, mass_flow_at(&q->motor, t),
						       &rows[n].p, err)))
				return rc;
			n++;
		} else {
			warn_add(o, "no stability at guide exit: %s", e2.msg);
		}
	}
	/* density at altitude by eq 19's fit; the last burning instant's jet damping */
	rows[n] = (struct predict_run_stab){ .where = "burnout", .time_s = in->burn_time_s,
					     .altitude_m = o->r.burnout_altitude_m };
	if ((rc = predict_stability_at(&sv, o->r.burnout_velocity_mps,
				       in->rho_kg_m3 * exp(-o->r.burnout_altitude_m / PREDICT_DENSITY_SCALE_M),
				       q->motor.prop_mass_kg / q->motor.burn_time_s, &rows[n].p, err)))
		return rc;
	n++;
	if (o->have_numeric) {
		const struct predict_numeric_result *nr = &o->nr;
		rows[n] = (struct predict_run_stab){ .where = "peak speed",
						     .time_s = nr->max_velocity_time_s,
						     .altitude_m = nr->max_velocity_altitude_m };
		if ((rc = predict_stability_at(&sv, nr->max_velocity_mps,
					       in->rho_kg_m3 * exp(-nr->max_velocity_altitude_m /
								   PREDICT_DENSITY_SCALE_M),
					       mass_flow_at(&q->motor, nr->max_velocity_time_s),
					       &rows[n].p, err)))
			return rc;
	} else {
		rows[n] = rows[n - 1];	/* the closed form peaks at burnout */
		rows[n].where = "peak speed";
	}
	n++;
	o->n_stab = n;
	for (int i = 0; i < n; i++)
		if (rows[i].p.band != PREDICT_BAND_OK)
			warn_add(o, "dynamic stability at %s: %s (damping ratio %.3f)", rows[i].where,
				 predict_band_name(rows[i].p.band), rows[i].p.damping_ratio);
	return 0;
}

/* Cd from one apogee or from the flights, into o->in.cd. */
static int fit_cd(const struct predict_run_request *q, struct predict_run_report *o,
		  struct ad_error *err)
{
	int rc;

	if (given(q->fit_apogee_m)) {
		if ((rc = predict_fit_cd(&o->in, q->fit_apogee_m, &o->fitted_cd, err)))
			return rc;
	} else {
		o->flight_cd = calloc(q->n_flights + 1, sizeof(double));
		if (!o->flight_cd)
			return ad_error_set(err, AD_ERR_NOMEM, "out of memory");
		if ((rc = predict_fit_cd_flights(q->flights, q->n_flights, &o->fit, o->flight_cd, err)))
			return rc;
		o->fitted_cd = o->fit.cd;
	}
	o->in.cd = o->fitted_cd;
	return 0;
}

/* The warnings of the closed form: Mach, thrust-to-weight, no liftoff. */
static void closed_form_warnings(struct predict_run_report *o)
{
	if (o->mach > PREDICT_MACH_LIMIT)
		warn_add(o, "Mach %.2f at burnout is above %.1f: constant Cd is no longer valid "
			 "(the transonic drag rise is not modelled, the apogee is optimistic)",
			 o->mach, PREDICT_MACH_LIMIT);
	if (o->r.warnings & PREDICT_WARN_LOW_TW)
		warn_add(o, "thrust-to-weight %.2f is below %.0f: slow off the launch guide",
			 o->r.thrust_to_weight, PREDICT_MIN_THRUST_TO_WEIGHT);
	if (o->r.warnings & PREDICT_WARN_STICKS)
		warn_add(o, "average thrust %.1f N does not exceed the launch weight %.1f N: the "
			 "closed form flies on the average mass, the real rocket may not leave the pad",
			 o->in.thrust_n, o->r.launch_mass_kg * o->in.g_mps2);
}

/* Apogee against Cd over the sweep. */
static int sweep(const struct predict_run_request *q, struct predict_run_report *o,
		 struct ad_error *err)
{
	int rc;

	o->sweep = malloc((q->sweep_n + 1) * 2 * sizeof(double));
	if (!o->sweep)
		return ad_error_set(err, AD_ERR_NOMEM, "out of memory");
	for (size_t i = 0; i < q->sweep_n; i++) {
		struct predict_input s = o->in;
		struct predict_result sr;
		s.cd = q->sweep_from + q->sweep_step * (double)i;
		if ((rc = predict_closed_form(&s, &sr, err)))
			return rc;
		o->sweep[2 * i] = s.cd;
		o->sweep[2 * i + 1] = sr.apogee_m;
		o->n_sweep = i + 1;
	}
	return 0;
}

/* The integrator beside the closed form, and the comparison. */
static int numeric(const struct predict_run_request *q, struct predict_run_report *o,
		   struct ad_error *err)
{
	struct predict_numeric_options no;
	const struct motor_curve *c = q->motor.curve;
	int rc;

	predict_numeric_options_init(&no);
	if (q->const_thrust || !c || c->n == 0) {
		no.thrust_model = PREDICT_THRUST_CONSTANT;
	} else {
		no.curve_t_s = c->t_s;
		no.curve_f_n = c->f_n;
		no.curve_n = c->n;
	}
	no.constant_mass = q->const_mass;
	no.constant_density = q->const_rho;
	no.record_steps = q->record_steps;
	if ((rc = predict_numeric(&o->in, &no, &o->nr, err)))
		return rc;
	o->have_numeric = 1;
	o->numeric_rows[0] = row("apogee (m)", o->r.apogee_m, o->nr.apogee_m);
	o->numeric_rows[1] = row("burnout velocity (m/s)", o->r.burnout_velocity_mps,
				 o->nr.burnout_velocity_mps);
	o->numeric_rows[2] = row("max velocity (m/s)", o->r.burnout_velocity_mps, o->nr.max_velocity_mps);
	o->numeric_rows[3] = row("time to apogee (s)", o->r.time_to_apogee_s, o->nr.time_to_apogee_s);
	if (o->nr.max_velocity_mps / o->sound_mps > PREDICT_MACH_LIMIT && o->mach <= PREDICT_MACH_LIMIT)
		warn_add(o, "numeric peak speed Mach %.2f is above %.1f: constant Cd is no "
			 "longer valid", o->nr.max_velocity_mps / o->sound_mps, PREDICT_MACH_LIMIT);
	return 0;
}

static int caporaso(struct predict_run_report *o, struct ad_error *err)
{
	int rc = predict_caporaso(o->in.thrust_n, o->r.avg_boost_mass_kg, o->r.burnout_mass_kg,
				  o->r.k_kg_per_m, o->in.burn_time_s, o->in.g_mps2, &o->cap, err);

	if (rc)
		return rc;
	o->caporaso_rows[0] = row("burnout velocity (m/s)", o->cap.burnout_velocity,
				  o->r.burnout_velocity_mps);
	o->caporaso_rows[1] = row("burnout altitude (m)", o->cap.burnout_altitude,
				  o->r.burnout_altitude_m);
	o->caporaso_rows[2] = row("coast time (s)", o->cap.coast_time_s, o->r.coast_time_s);
	o->caporaso_rows[3] = row("apogee (m)", o->cap.apogee, o->r.apogee_m);
	return 0;
}

int predict_run(const struct predict_run_request *q, struct predict_run_report *o,
		struct ad_error *err)
{
	int rc;

	memset(o, 0, sizeof(*o));
	o->delay_s = o->deploy_alt_m = o->deploy_vel_mps = NAN;
	o->opt_mass_kg = o->opt_apogee_m = o->fitted_cd = NAN;
	predict_run_input(q, &o->in);
	if ((q->fit_cd && (rc = fit_cd(q, o, err))) || (rc = predict_closed_form(&o->in, &o->r, err)))
		return rc;
	o->sound_mps = predict_speed_of_sound(predict_fahrenheit_to_kelvin(q->temp_f));
	o->mach = o->r.burnout_velocity_mps / o->sound_mps;
	closed_form_warnings(o);
	if (q->motor.n_delays > 0)
		predict_nearest_delay(&o->in, &o->r, q->motor.delays_s, q->motor.n_delays, &o->delay_s,
				      &o->deploy_alt_m, &o->deploy_vel_mps);
	if (q->optimize_mass &&
	    (rc = predict_optimum_mass(&o->in, &o->opt_mass_kg, &o->opt_apogee_m, &o->opt_bound, err)))
		return rc;
	if ((q->sweep_n && (rc = sweep(q, o, err))) || (q->caporaso && (rc = caporaso(o, err))) ||
	    (q->numeric && (rc = numeric(q, o, err))))
		return rc;
	return stability_rows(q, o, err);
}

void predict_run_free(struct predict_run_report *o)
{
	free(o->sweep);
	free(o->flight_cd);
	predict_numeric_result_free(&o->nr);
	o->sweep = NULL;
	o->flight_cd = NULL;
}
