/*
 * damping.c - balance records to C1, C2, zeta and the rest (damping.h;
 * formulas in docs/stability.md).
 */
#include "analysis/damping.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common/log.h"
#include "common/util.h"

static double sq(double v)
{
	return v * v;
}

int damping_record_init(struct damping_record *r, const char *name, const double *t_s,
			const double *angle_rad, size_t n, struct ad_error *err)
{
	double dt;

	memset(r, 0, sizeof(*r));
	r->name = name;
	r->t_s = t_s;
	r->angle_rad = angle_rad;
	r->n = n;
	if (n < DAMPING_MIN_SAMPLES)
		return ad_error_set(err, AD_ERR_ARG, "%s: %zu samples: too short for a decay analysis",
				    name, n);
	dt = (t_s[n - 1] - t_s[0]) / (double)(n - 1);
	for (size_t i = 1; i < n; i++) {
		double d = t_s[i] - t_s[i - 1];
		if (fabs(d - dt) > DAMPING_UNIFORM_TOL * dt)
			return ad_error_set(err, AD_ERR_FORMAT,
					    "%s: sampling is not uniform (step %.6g s at t=%.6g s, mean %.6g s): the estimators need a fixed rate",
					    name, d, t_s[i - 1], dt);
	}
	r->rate_hz = 1.0 / dt;
	r->min_rad = r->max_rad = angle_rad[0];
	for (size_t i = 0; i < n; i++) {
		r->min_rad = fmin(r->min_rad, angle_rad[i]);
		r->max_rad = fmax(r->max_rad, angle_rad[i]);
	}
	return 0;
}

int damping_find_releases(struct damping_record *r, double threshold_deg, double min_hold_s,
			  struct ad_error *err)
{
	struct oscill_release_opts ro = { 0 };

	free(r->rel);
	r->rel = NULL;
	r->n_rel = 0;
	ro.threshold_rad = threshold_deg / AD_DEG_PER_RAD;
	ro.min_hold_s = min_hold_s;
	return oscill_find_releases(r->angle_rad, r->n, r->rate_hz, &ro, &r->rel, &r->n_rel, err);
}

void damping_record_free(struct damping_record *r)
{
	free(r->rel);
	r->rel = NULL;
	r->n_rel = 0;
}

/* A raw count of 0 or maxdata is the converter's end of range: a clipped sensor. */
static int check_raw(const struct damping_record *r, const struct oscill_release *rel,
		     struct ad_error *err)
{
	for (size_t i = rel->hold_start; r->raw && i < rel->end; i++)
		if (r->raw[i] <= 0 || r->raw[i] >= r->maxdata)
			return ad_error_set(err, AD_ERR_RANGE,
					    "the angle sensor is at the end of the ADC's range (raw %.0f of 0..%.0f) at t=%.3f s: clipped sensor; reduce the release angle or the channel's gain",
					    r->raw[i], r->maxdata, r->t_s[i]);
	return 0;
}

int damping_fit_release(const struct damping_record *r, size_t k, const struct damping_options *o,
			struct damping_release *d, struct ad_error *err)
{
	const struct oscill_release *rel = &r->rel[k];
	const double *x = r->angle_rad + rel->release;
	size_t n = rel->end - rel->release;
	struct oscill_opts oo = { 0 };
	int rc;

	memset(d, 0, sizeof(*d));
	d->index = k + 1;
	d->release_time_s = r->t_s[rel->release];
	d->end_time_s = r->t_s[rel->end - 1];
	d->hold_angle_deg = rel->hold_angle_rad * AD_DEG_PER_RAD;
	oo.fit_drift = o->fit_drift;
	rc = oscill_analyse(x, n, r->rate_hz, &oo, &d->fit, err);
	if (rc == 0)
		rc = check_raw(r, rel, err);
	if (rc == 0)
		rc = oscill_check_clipping(x, n, r->rate_hz, d->fit.nls.freq_hz, r->min_rad,
					   r->max_rad, err);
	if (rc < 0)
		ad_error_prefix(err, "%s: release %zu at t=%.3f s", r->name, k + 1, d->release_time_s);
	else
		d->ok = 1;
	return rc;
}

int damping_tare_of(const struct damping_record *r, const struct damping_options *o,
		    struct damping_tare *tr, struct ad_error *err)
{
	double *wn2 = calloc(r->n_rel + 1, sizeof(*wn2)), *dd = calloc(r->n_rel + 1, sizeof(*dd));
	size_t m = 0;

	memset(tr, 0, sizeof(*tr));
	if (!wn2 || !dd) {
		free(wn2);
		free(dd);
		return ad_error_set(err, AD_ERR_NOMEM, "out of memory");
	}
	for (size_t k = 0; k < r->n_rel; k++) {
		struct damping_release d;
		struct ad_error e2 = AD_ERROR_INIT(ad_error_log(err));
		if (damping_fit_release(r, k, o, &d, &e2) < 0) {
			ad_warn(err, "tare %s", e2.msg);
			oscill_result_free(&d.fit);
			continue;
		}
		wn2[m] = sq(d.fit.omega_d_rad_s) + sq(d.fit.damping_per_s);
		dd[m] = d.fit.damping_per_s;
		if (m == 0) {
			/* one release: its own propagated errors */
			tr->omega_n2_stderr = 2 * hypot(d.fit.omega_d_rad_s * d.fit.omega_d_stderr_rad_s,
							d.fit.damping_per_s * d.fit.damping_stderr_per_s);
			tr->damping_stderr = d.fit.damping_stderr_per_s;
		}
		m++;
		oscill_result_free(&d.fit);
	}
	tr->n_releases = m;
	if (m > 1) {
		oscill_mean_stderr(wn2, m, &tr->omega_n2, &tr->omega_n2_stderr);
		oscill_mean_stderr(dd, m, &tr->damping_per_s, &tr->damping_stderr);
	} else if (m == 1) {
		tr->omega_n2 = wn2[0];
		tr->damping_per_s = dd[0];
	}
	free(wn2);
	free(dd);
	if (m == 0)
		return ad_error_set(err, AD_ERR_ARG, "%s: no usable release in the tare record", r->name);
	return 0;
}

int damping_coast_of(const struct damping_record *r, double inertia_kgm2,
		     struct damping_coast *cd, struct ad_error *err)
{
	int rc = oscill_coast_down(r->angle_rad, r->n, r->rate_hz, &cd->fit, err);

	if (rc < 0) {
		ad_error_prefix(err, "%s", r->name);
		return rc;
	}
	cd->c_mech_nms = inertia_kgm2 > 0 ? cd->fit.viscous_per_s * inertia_kgm2 : NAN;
	cd->m_f_nm = inertia_kgm2 > 0 ? cd->fit.coulomb_rad_per_s2 * inertia_kgm2 : NAN;
	return 0;
}

int damping_coulomb_significant(const struct oscill_result *f)
{
	return f->coulomb_valid && f->coulomb_rad > DAMPING_COULOMB_SIGMA * f->coulomb_stderr_rad;
}

/* Mean of v over rows [a, b). */
static double mean_of(const double *v, size_t a, size_t b)
{
	double s = 0;

	for (size_t i = a; i < b; i++)
		s += v[i];
	return b > a ? s / (double)(b - a) : NAN;
}

/*
 * Airspeed and density over rows [a, b): the pitot's dynamic pressure q
 * and the air temperature; rho = p / (R T) (ideal gas), V = sqrt(2 q / rho).
 */
static void air_for(const struct damping_options *o, const struct damping_air *air, size_t a,
		    size_t b, double *V, double *rho)
{
	double T_k = DAMPING_ISA_TEMP_K;

	if (air && air->temperature) {
		double v = mean_of(air->temperature, a, b);
		T_k = air->temperature_kelvin ? v : v + DAMPING_KELVIN_AT_0C;
	}
	*rho = o->rho_kg_m3 > 0 ? o->rho_kg_m3 : o->pressure_pa / (DAMPING_R_AIR_J_KGK * T_k);
	if (o->airspeed_mps >= 0) {
		*V = o->airspeed_mps;
	} else if (air && air->pitot_pa) {
		double q = mean_of(air->pitot_pa, a, b);
		*V = q > 0 ? sqrt(2.0 * q / *rho) : 0.0;
	} else {
		*V = NAN;
	}
}

/* The coefficients' inputs: the fit, I_L, the air, a tare or coast-down. */
static void coeff_input(const struct damping_options *o, const struct damping_report *rep,
			const struct oscill_result *f, double V, double rho,
			struct oscill_coeff_input *in)
{
	int have_i = o->inertia_kgm2 > 0;

	memset(in, 0, sizeof(*in));
	in->omega_d_rad_s = f->omega_d_rad_s;
	in->omega_d_stderr = f->omega_d_stderr_rad_s;
	in->damping_per_s = f->damping_per_s;
	in->damping_stderr = f->damping_stderr_per_s;
	in->cov_damping_omega = f->cov_damping_omega;
	in->inertia_kgm2 = have_i ? o->inertia_kgm2 : 1.0;
	in->inertia_stderr_kgm2 = have_i ? o->inertia_stderr_kgm2 : 0.0;
	in->airspeed_mps = isfinite(V) ? V : 0;
	in->rho_kg_m3 = rho;
	in->ref_area_m2 = o->ref_area_m2 > 0 ? o->ref_area_m2 : 0;
	in->ref_length_m = o->ref_length_m > 0 ? o->ref_length_m : 0;
	if (rep->has_tare) {
		in->has_tare = 1;
		in->tare_omega_n2 = rep->tare.omega_n2;
		in->tare_omega_n2_stderr = rep->tare.omega_n2_stderr;
		in->tare_damping_per_s = rep->tare.damping_per_s;
		in->tare_damping_stderr = rep->tare.damping_stderr;
	}
	if (rep->has_coast) {
		/* mechanical viscous damping: D_mech = c_mech / (2 I_L) = a / 2 */
		in->has_tare = 1;
		in->tare_damping_per_s = rep->coast.fit.viscous_per_s / 2;
		in->tare_damping_stderr = rep->coast.fit.viscous_stderr_per_s / 2;
	}
}

/* Release d's numbers from its fit; d->ok = 0 with the reason when there are none. */
static void fill_values(const struct damping_options *o, const struct damping_report *rep,
			struct damping_release *d, double V, double rho, struct ad_error *err)
{
	struct oscill_coeff_input in;
	struct oscill_coeffs k;
	struct ad_error e2 = AD_ERROR_INIT(ad_error_log(err));
	struct damping_values *v = &d->v;
	const struct oscill_result *f = &d->fit;
	int have_i = o->inertia_kgm2 > 0;

	coeff_input(o, rep, f, V, rho, &in);
	if (oscill_coefficients(&in, &k, &e2) < 0) {
		d->ok = 0;
		snprintf(d->error, sizeof(d->error), "release %zu at t=%.3f s: %s", d->index,
			 d->release_time_s, e2.msg);
		return;
	}
	v->damped_freq_hz = k.damped_freq_hz;
	v->damped_freq_stderr_hz = k.damped_freq_stderr_hz;
	v->natural_freq_hz = k.natural_freq_hz;
	v->natural_freq_stderr_hz = k.natural_freq_stderr_hz;
	v->damping_per_s = k.damping_per_s;
	v->damping_stderr_per_s = k.damping_stderr;
	v->zeta = k.zeta;
	v->zeta_stderr = k.zeta_stderr;
	v->inertia_kgm2 = have_i ? o->inertia_kgm2 : NAN;
	v->c1 = have_i ? k.c1_nm_per_rad : NAN;
	v->c1_stderr = have_i ? k.c1_stderr : NAN;
	v->c2 = have_i ? k.c2_nms_per_rad : NAN;
	v->c2_stderr = have_i ? k.c2_stderr : NAN;
	v->airspeed_mps = V;
	v->rho_kg_m3 = rho;
	v->k1 = have_i && k.has_k ? k.k1_m3 : NAN;
	v->k1_stderr = have_i && k.has_k ? k.k1_stderr : NAN;
	v->k2 = have_i && k.has_k ? k.k2_m4 : NAN;
	v->k2_stderr = have_i && k.has_k ? k.k2_stderr : NAN;
	v->cm_alpha = have_i && k.has_cm ? k.cm_alpha_per_rad : NAN;
	v->cm_alpha_stderr = have_i && k.has_cm ? k.cm_alpha_stderr : NAN;
	v->cm_q_sum = have_i && k.has_cm ? k.cm_q_sum_per_rad : NAN;
	v->cm_q_sum_stderr = have_i && k.has_cm ? k.cm_q_sum_stderr : NAN;
	v->coulomb_rad = f->coulomb_valid ? f->coulomb_rad : NAN;
	v->coulomb_stderr_rad = f->coulomb_valid ? f->coulomb_stderr_rad : NAN;
	v->coulomb_damping_per_s = f->coulomb_valid ? f->coulomb_damping_per_s : NAN;
	v->fft = (struct damping_method_stats){ f->fft.freq_hz, f->fft.freq_stderr_hz, NAN, NAN };
	v->logdec = (struct damping_method_stats){ f->logdec.freq_hz, f->logdec.freq_stderr_hz,
						   f->logdec.damping_per_s,
						   f->logdec.damping_stderr_per_s };
	v->nls = (struct damping_method_stats){ f->nls.freq_hz, f->nls.freq_stderr_hz,
						f->nls.damping_per_s, f->nls.damping_stderr_per_s };
}

/*
 * Summary of one quantity over the analysed releases: with several, the
 * mean and the standard error of the mean (their scatter, which includes
 * turbulence and release-to-release effects); with one, its value and
 * its own propagated standard error. vals has room for every release.
 */
static void summarise(const struct damping_report *rep, double *vals, size_t off_v,
		      size_t off_se, double *mean, double *se)
{
	size_t n = 0, single = 0;

	for (size_t k = 0; k < rep->n_releases; k++) {
		const struct damping_release *d = &rep->releases[k];
		double x;
		if (!d->ok)
			continue;
		memcpy(&x, (const char *)&d->v + off_v, sizeof(x));
		if (!isfinite(x))
			continue;
		vals[n++] = x;
		single = k;
	}
	if (n == 0) {
		*mean = NAN;
		if (se)
			*se = NAN;
	} else if (n == 1) {
		*mean = vals[0];
		if (se && off_se == (size_t)-1)
			*se = NAN;
		else if (se)
			memcpy(se, (const char *)&rep->releases[single].v + off_se, sizeof(*se));
	} else {
		double m, s;
		oscill_mean_stderr(vals, n, &m, &s);
		*mean = m;
		if (se)
			*se = s;
	}
}

#define SUM(field, sefield)                                                         \
	summarise(rep, vals, offsetof(struct damping_values, field),                \
		  offsetof(struct damping_values, sefield), &rep->summary.field,    \
		  &rep->summary.sefield)
#define SUM1(field)                                                                 \
	summarise(rep, vals, offsetof(struct damping_values, field), (size_t)-1,    \
		  &rep->summary.field, NULL)

/* The summary over the releases, the band and Mandell's responses. */
static int summarise_all(struct damping_report *rep, struct ad_error *err)
{
	double *vals = malloc((rep->n_releases + 1) * sizeof(*vals)), c1;
	struct ad_error e2 = AD_ERROR_INIT(ad_error_log(err));

	if (!vals)
		return ad_error_set(err, AD_ERR_NOMEM, "out of memory");
	SUM(damped_freq_hz, damped_freq_stderr_hz);
	SUM(natural_freq_hz, natural_freq_stderr_hz);
	SUM(damping_per_s, damping_stderr_per_s);
	SUM(zeta, zeta_stderr);
	SUM(c1, c1_stderr);
	SUM(c2, c2_stderr);
	SUM1(inertia_kgm2);
	SUM1(airspeed_mps);
	SUM1(rho_kg_m3);
	SUM(k1, k1_stderr);
	SUM(k2, k2_stderr);
	SUM(cm_alpha, cm_alpha_stderr);
	SUM(cm_q_sum, cm_q_sum_stderr);
	SUM(coulomb_rad, coulomb_stderr_rad);
	SUM1(coulomb_damping_per_s);
	SUM(fft.freq_hz, fft.freq_stderr_hz);
	SUM(logdec.freq_hz, logdec.freq_stderr_hz);
	SUM(logdec.damping_per_s, logdec.damping_stderr_per_s);
	SUM(nls.freq_hz, nls.freq_stderr_hz);
	SUM(nls.damping_per_s, nls.damping_stderr_per_s);
	free(vals);
	rep->summary.fft.damping_per_s = rep->summary.fft.damping_stderr_per_s = NAN;
	/* the band from the stiffness sign and zeta (C1 via w_n^2 when I_L is unknown) */
	c1 = isfinite(rep->summary.c1) ? rep->summary.c1 : rep->summary.natural_freq_hz;
	rep->band = oscill_band(c1, rep->summary.zeta);
	if (isfinite(rep->summary.c1) &&
	    oscill_responses(rep->summary.inertia_kgm2, rep->summary.c1, rep->summary.zeta,
			     &rep->responses, &e2) == 0)
		rep->has_responses = 1;
	return 0;
}

int damping_analyse(const struct damping_record *r, const struct damping_air *air,
		    const struct damping_options *o, const struct damping_tare *tare,
		    const struct damping_coast *coast, struct damping_report *rep,
		    struct ad_error *err)
{
	memset(rep, 0, sizeof(*rep));
	rep->rate_hz = r->rate_hz;
	if (tare) {
		rep->tare = *tare;
		rep->has_tare = 1;
	}
	if (coast) {
		rep->coast = *coast;
		rep->has_coast = 1;
	}
	rep->releases = calloc(r->n_rel + 1, sizeof(*rep->releases));
	if (!rep->releases)
		return ad_error_set(err, AD_ERR_NOMEM, "out of memory");
	rep->n_releases = r->n_rel;
	for (size_t k = 0; k < r->n_rel; k++) {
		struct damping_release *d = &rep->releases[k];
		struct ad_error e2 = AD_ERROR_INIT(ad_error_log(err));
		double V, rho;

		if (damping_fit_release(r, k, o, d, &e2) < 0) {
			ad_strlcpy(d->error, e2.msg, sizeof(d->error));
			continue;
		}
		air_for(o, air, r->rel[k].release, r->rel[k].end, &V, &rho);
		fill_values(o, rep, d, V, rho, err);
		if (d->ok) {
			rep->n_ok++;
			rep->any_inconsistent |= d->fit.inconsistent;
			rep->any_coulomb |= damping_coulomb_significant(&d->fit);
		}
	}
	if (rep->n_ok == 0)
		return ad_error_set(err, AD_ERR_NUMERIC, "%s: no release could be analysed (%zu found)",
				    r->name, rep->n_releases);
	return summarise_all(rep, err);
}

void damping_report_free(struct damping_report *rep)
{
	for (size_t k = 0; k < rep->n_releases; k++)
		oscill_result_free(&rep->releases[k].fit);
	free(rep->releases);
	rep->releases = NULL;
	rep->n_releases = 0;
}

int damping_fit_rows(const struct damping_record *r, const struct damping_release *d, size_t k,
		     double **rows_out, size_t *n_out, struct ad_error *err)
{
	const struct oscill_release *rel = &r->rel[k];
	const struct oscill_result *f = &d->fit;
	size_t n = rel->end - rel->release;
	double *rows = malloc(n * 5 * sizeof(*rows));

	if (!rows)
		return ad_error_set(err, AD_ERR_NOMEM, "out of memory");
	for (size_t i = 0; i < n; i++) {
		double t = (double)i / r->rate_hz, e = f->amplitude_rad * exp(-f->damping_per_s * t);
		double c = f->offset_rad + f->drift_rad_per_s * t;
		double fit = e * sin(f->omega_d_rad_s * t + f->phase_rad) + c;
		double x = r->angle_rad[rel->release + i];
		rows[5 * i] = t;
		rows[5 * i + 1] = x * AD_DEG_PER_RAD;
		rows[5 * i + 2] = fit * AD_DEG_PER_RAD;
		rows[5 * i + 3] = (c + e) * AD_DEG_PER_RAD;
		rows[5 * i + 4] = (x - fit) * AD_DEG_PER_RAD;
	}
	*rows_out = rows;
	*n_out = n;
	return 0;
}
