/*
 * cmd_damping.c - `aerodaq damping RUN`: C1, C2, damping ratio and natural
 * frequency of a model on a yaw/damping balance from its free decays
 * (issue 4; formulas in docs/stability.md, estimators in analysis/oscill.h).
 */
#include <getopt.h>
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include <cjson/cJSON.h>

#include "analysis/oscill.h"
#include "analysis/plot.h"
#include "analysis/spectrum.h"
#include "analysis/db/store.h"
#include "analysis/cmd/cli.h"
#include "common/log.h"
#include "common/units.h"
#include "common/util.h"
#include "common/format/rig.h"
#include "common/format/series.h"

#define RAD2DEG (180.0 / AD_PI)
/* Specific gas constant of dry air, J/(kg K) (ISO 2533:1975 / ICAO 1993). */
#define DAMPING_R_AIR 287.05287
/* ISA sea level: 15 degC, 101325 Pa (ISO 2533) when nothing was measured. */
#define DAMPING_DEFAULT_TEMP_K 288.15
#define DAMPING_DEFAULT_PRESSURE_PA 101325.0
/* A hold must be this far from rest when neither rig nor option says. */
#define DAMPING_DEFAULT_THRESHOLD_DEG 3.0

static double sq_(double v)
{
	return v * v;
}

/*
 * What the command computes: per release and as a summary. Kept in one
 * place so that other outputs (the store's --store) take them as they are.
 */
struct damping_method_stats {
	double freq_hz, freq_stderr_hz;
	double damping_per_s, damping_stderr_per_s;	/* NAN for fft */
};

struct damping_values {
	double damped_freq_hz, damped_freq_stderr_hz;
	double natural_freq_hz, natural_freq_stderr_hz;
	double damping_per_s, damping_stderr_per_s;
	double zeta, zeta_stderr;
	double c1, c1_stderr, c2, c2_stderr;	/* N m/rad, N m s/rad; NAN without I_L */
	double inertia_kgm2, airspeed_mps, rho_kg_m3;
	double k1, k1_stderr, k2, k2_stderr;	/* m^3, m^4; NAN without V, rho */
	double cm_alpha, cm_alpha_stderr, cm_q_sum, cm_q_sum_stderr;
	double coulomb_rad, coulomb_stderr_rad, coulomb_damping_per_s;
	struct damping_method_stats fft, logdec, nls;
};

struct damping_release {
	size_t index;		/* 1-based */
	double release_time_s, end_time_s, hold_angle_deg;
	int ok;
	char error[1100];
	struct oscill_result fit;
	struct damping_values v;
};

struct damping_tare {
	double omega_n2, omega_n2_stderr, damping_per_s, damping_stderr;
	size_t n_releases;
};

struct damping_coast {
	struct oscill_coast fit;
	double c_mech_nms, m_f_nm;	/* I_L times the fitted rates */
};

struct damping_report {
	double rate_hz;
	size_t n_releases, n_ok;
	struct damping_release *releases;
	struct damping_values summary;
	enum oscill_band band;
	int has_responses;
	struct oscill_responses responses;
	int any_inconsistent;
	int any_coulomb;	/* some release has Delta > 3 sigma */
	int has_tare, has_coast;
	struct damping_tare tare;
	struct damping_coast coast;
};

int cmd_damping(int argc, char **argv);
void help_damping(FILE *out);

void help_damping(FILE *out)
{
	fprintf(out,
		"Usage: aerodaq damping [OPTIONS] RUN\n"
		"\n"
		"Finds each release in a balance record (run file, or CSV/TSV with time and\n"
		"angle columns) and reports, per release and as mean +- standard error,\n"
		"the damped and natural frequency, damping rate D, damping ratio zeta,\n"
		"C1 = I_L (w_d^2 + D^2) (OpenRocket Ccm), C2 = 2 I_L D (Cdm), K1, K2,\n"
		"Cm_alpha and Cm_q + Cm_alphadot, Coulomb friction, Mandell's responses and\n"
		"OpenRocket's damping bands. Frequency by FFT, damping by logarithmic\n"
		"decrement, and the headline numbers by nonlinear least squares.\n"
		"\n"
		"Options:\n"
		"  --rig FILE           rig with a [balance] section (default: the run's rig_file)\n"
		"  --inertia KGM2       I_L of model plus balance (else the rig's inertia_kgm2)\n"
		"  --inertia-stderr KGM2  its standard uncertainty (propagated)\n"
		"  --airspeed MPS       tunnel airspeed (else from the pitot channel)\n"
		"  --rho KGM3           air density (else p / (R T) from --pressure and the\n"
		"                       temperature channel, or 15 degC)\n"
		"  --pressure PA        static pressure for the density (default 101325)\n"
		"  --ref-area M2, --ref-length M   for Cm_alpha and Cm_q + Cm_alphadot\n"
		"  --tare RUN           wind-off record with a spring: subtract its stiffness\n"
		"                       and damping\n"
		"  --coast-down RUN     wind-off spin-down: subtract the mechanical viscous\n"
		"                       damping, report the bearing's Coulomb moment\n"
		"  --angle-column C, --time-column C   columns (name or 1-based index)\n"
		"  --angle-unit deg|rad, --time-unit s|ms|us   units of a foreign file\n"
		"  --threshold DEG      a hold is at least this far from rest (rig: 3)\n"
		"  --min-hold S         shortest hold that counts (0.3)\n"
		"  --drift              fit a linear drift as well as the offset\n"
		"  --plot OUT           decay + fit, spectrum, residuals (.png .svg .pdf .txt)\n"
		"  --plot-release N     which release to plot (1)\n"
		"  --json               one JSON object on stdout\n"
		"  --store --vehicle NAME [--db PATH]   store the run in the database and\n"
		"                       write I_L, K1, K2 onto the vehicle\n"
		"  -v, --verbose        more messages\n"
		"\n"
		"Exit status: 0 ok, 1 failure, 2 bad input (no release, clipped sensor,\n"
		"overdamped or too short decay, malformed file).\n");
}

struct opts {
	const char *run, *rig, *tare, *coast, *plot;
	const char *angle_col, *time_col, *angle_unit, *time_unit;
	double inertia, inertia_se, airspeed, rho, pressure, area, length, threshold_deg, min_hold;
	int plot_release, json, drift, verbose;
	int store;			/* --store --vehicle NAME [--db PATH] */
	const char *vehicle, *db;
};

static void load_rig_for(const char *path, const struct ad_table *t, struct rig *rig, int *have)
{
	struct ad_error err = CLI_ERROR;
	const char *rp = path ? path : table_meta(t, "rig_file");
	struct stat st;

	*have = 0;
	if (!rp)
		return;
	if (!path && stat(rp, &st) != 0) {
		cli_info("the run's rig %s is not here; give --rig for its [balance] values", rp);
		return;
	}
	if (rig_load(rp, rig, &err) < 0) {
		if (path)
			cli_die_err(&err);
		cli_warn("%s (the run's rig): %s", rp, err.msg);
		return;
	}
	*have = 1;
}

/* Column of a channel of quantity q in a run file (metadata), or by suffix. */
static int find_column(const struct ad_table *t, const char *chan_name, const char *quantity,
		       const char *const *suffixes)
{
	const struct runfile_channel *ch = NULL;

	if (chan_name && chan_name[0])
		ch = runfile_channel_named(t, chan_name);
	if (!ch || !(ch->have & RUNFILE_HAVE_COLUMN))
		ch = runfile_channel_of_quantity(t, quantity);
	if (ch && (ch->have & RUNFILE_HAVE_COLUMN))
		return table_column(t, ch->column);
	for (size_t c = 0; c < t->n_cols; c++)
		for (const char *const *s = suffixes; *s; s++) {
			size_t ln = strlen(t->col_names[c]), ls = strlen(*s);
			if (ln > ls && strcmp(t->col_names[c] + ln - ls, *s) == 0)
				return (int)c;
		}
	return -1;
}

/* Mean of column c over rows [a, b). */
static double col_mean(const struct ad_table *t, int c, size_t a, size_t b)
{
	double s = 0;
	for (size_t i = a; i < b; i++)
		s += t->cols[c][i];
	return b > a ? s / (double)(b - a) : NAN;
}

/*
 * Airspeed and density of rows [a, b): the pitot's dynamic pressure q and
 * the air temperature; rho = p / (R T) (ideal gas), V = sqrt(2 q / rho).
 */
static void air_for(const struct opts *o, const struct ad_table *t, int cp, int ct,
		    const char *tunit, size_t a, size_t b, double *V, double *rho)
{
	double T_k = DAMPING_DEFAULT_TEMP_K;

	if (ct >= 0 && t && t->cols[ct]) {
		double v = col_mean(t, ct, a, b);
		/* the column's unit through the unit table (degC when unknown) */
		const struct ad_unit *u = ad_unit_find(tunit, AD_Q_TEMPERATURE);
		T_k = u ? ad_unit_to_si(u, v) : v + AD_ZERO_C_K;
	}
	*rho = o->rho > 0 ? o->rho : o->pressure / (DAMPING_R_AIR * T_k);
	if (o->airspeed >= 0)
		*V = o->airspeed;
	else if (cp >= 0 && t && t->cols[cp]) {
		double q = col_mean(t, cp, a, b);
		*V = q > 0 ? sqrt(2.0 * q / *rho) : 0.0;
	} else {
		*V = NAN;
	}
}

static int uniform_rate(const struct series *s, double *rate, struct ad_error *err)
{
	double dt = (s->t_s[s->n - 1] - s->t_s[0]) / (double)(s->n - 1);

	for (size_t i = 1; i < s->n; i++) {
		double d = s->t_s[i] - s->t_s[i - 1];
		if (fabs(d - dt) > 0.02 * dt)
			return ad_error_set(err, AD_ERR_FORMAT,
					    "%s: sampling is not uniform (step %.6g s at t=%.6g s, mean %.6g s): the estimators need a fixed rate",
					    s->table->path, d, s->t_s[i - 1], dt);
	}
	*rate = 1.0 / dt;
	return 0;
}

/* Loads a record and its releases: the common part of RUN, --tare. */
struct record {
	struct series s;
	double rate;
	struct oscill_release *rel;
	size_t n_rel;
	double vmin, vmax;
	double *raw;		/* the angle's raw ADC counts, when the run file has them */
	double maxdata;
};

/*
 * A run file written by the acquisition has the angle's raw counts
 * (channel.NAME.raw_column) and the ADC's maxdata: a count of 0 or
 * maxdata is the converter's end of range, i.e. a clipped sensor.
 * Returns the raw column's name (owned by the table) or NULL.
 */
static const char *raw_column_name(const struct record *r, double *maxdata)
{
	const struct ad_table *t = r->s.table;
	const struct runfile_channel *ch = runfile_channel_of_column(t, r->s.value_column);

	if (!ch || !(ch->have & RUNFILE_HAVE_RAW_COLUMN) || !(ch->have & RUNFILE_HAVE_MAXDATA) ||
	    table_column(t, ch->raw_column) < 0)
		return NULL;
	*maxdata = ch->maxdata;
	return ch->raw_column;
}

/*
 * The other columns a record needs besides time and angle (raw counts,
 * pitot, temperature), in one more narrow read of the file; names[i] NULL
 * for a column not wanted. Returns the table (NULL if none wanted).
 */
static struct ad_table *read_aux(const char *path, const char *const *names, size_t n,
				 size_t n_rows)
{
	const char *cols[4];
	size_t nc = 0;
	struct table_read_opts to = { 0 };
	struct ad_error err = CLI_ERROR;
	struct ad_table *aux = NULL;

	for (size_t i = 0; i < n; i++)
		if (names[i])
			cols[nc++] = names[i];
	if (!nc)
		return NULL;
	to.columns = cols;
	to.n_columns = nc;
	if (table_read(path, &to, &aux, &err) < 0)
		cli_die_err(&err);
	if (aux->n_rows != n_rows)
		cli_die(2, "%s: %zu rows in the second read for %zu in the first", path, aux->n_rows,
			n_rows);
	return aux;
}

/* Takes the raw column out of aux into r->raw. */
static void attach_raw(struct record *r, struct ad_table *aux, const char *rawc)
{
	int c = aux && rawc ? table_column(aux, rawc) : -1;

	if (c < 0 || !aux->cols[c])
		return;
	r->raw = aux->cols[c];
	aux->cols[c] = NULL;
}

static void record_read(const struct opts *o, const char *path, struct record *r)
{
	struct series_opts so = { 0 };
	struct ad_error err = CLI_ERROR;

	memset(r, 0, sizeof(*r));
	so.quantity = "angle";
	so.value_col = o->angle_col;
	so.time_col = o->time_col;
	so.value_unit = o->angle_unit;
	so.time_unit = o->time_unit;
	if (series_load(path, &so, &r->s, &err) < 0)
		cli_die_err(&err);
	if (r->s.n < 32)
		cli_die(2, "%s: %zu samples: too short for a decay analysis", path, r->s.n);
	if (uniform_rate(&r->s, &r->rate, &err) < 0)
		cli_die_err(&err);
	r->vmin = r->vmax = r->s.v[0];
	for (size_t i = 0; i < r->s.n; i++) {
		if (r->s.v[i] < r->vmin)
			r->vmin = r->s.v[i];
		if (r->s.v[i] > r->vmax)
			r->vmax = r->s.v[i];
	}
}

static void record_releases(const struct opts *o, const char *path, double threshold_deg,
			    struct record *r)
{
	struct oscill_release_opts ro = { 0 };
	struct ad_error err = CLI_ERROR;

	ro.threshold_rad = threshold_deg / RAD2DEG;
	ro.min_hold_s = o->min_hold;
	if (oscill_find_releases(r->s.v, r->s.n, r->rate, &ro, &r->rel, &r->n_rel, &err) < 0)
		cli_die_err(&err);
	if (r->n_rel == 0)
		cli_die(2,
			"%s: no release found: the angle is never held still (%.2g s) at least %.3g deg "
			"away from rest (range %.3g .. %.3g deg); check --angle-column/--angle-unit, "
			"or lower --threshold / --min-hold",
			path, o->min_hold > 0 ? o->min_hold : 0.3, threshold_deg, r->vmin * RAD2DEG,
			r->vmax * RAD2DEG);
}

static void record_free(struct record *r)
{
	free(r->raw);
	free(r->rel);
	series_free(&r->s);
}

/* Analyses release k of r into d; returns 0 or the error (message in err). */
static int analyse_release(const struct opts *o, const struct record *r, size_t k,
			   struct damping_release *d, struct ad_error *err)
{
	const struct oscill_release *rel = &r->rel[k];
	struct oscill_opts oo = { 0 };
	int rc;

	memset(d, 0, sizeof(*d));
	d->index = k + 1;
	d->release_time_s = r->s.t_s[rel->release];
	d->end_time_s = r->s.t_s[rel->end - 1];
	d->hold_angle_deg = rel->hold_angle_rad * RAD2DEG;
	oo.fit_drift = o->drift;
	rc = oscill_analyse(r->s.v + rel->release, rel->end - rel->release, r->rate, &oo, &d->fit,
			    err);
	if (rc == 0 && r->raw) {
		for (size_t i = rel->hold_start; i < rel->end; i++)
			if (r->raw[i] <= 0 || r->raw[i] >= r->maxdata) {
				rc = ad_error_set(err, AD_ERR_RANGE,
						  "the angle sensor is at the end of the ADC's range (raw %.0f of 0..%.0f) at t=%.3f s: clipped sensor; reduce the release angle or the channel's gain",
						  r->raw[i], r->maxdata, r->s.t_s[i]);
				break;
			}
	}
	if (rc == 0)
		rc = oscill_check_clipping(r->s.v + rel->release, rel->end - rel->release, r->rate,
					   d->fit.nls.freq_hz, r->vmin, r->vmax, err);
	if (rc < 0)
		ad_error_prefix(err, "%s: release %zu at t=%.3f s", r->s.table->path, k + 1,
				d->release_time_s);
	else
		d->ok = 1;
	return rc;
}

/* ---- tare and coast-down ------------------------------------------------ */

static void tare_from(const struct opts *o, double threshold_deg, struct damping_tare *tr)
{
	struct record r;
	double *wn2 = NULL, *dd = NULL;
	size_t m = 0;

	record_read(o, o->tare, &r);
	{
		const char *rawc = raw_column_name(&r, &r.maxdata);
		struct ad_table *aux = read_aux(o->tare, &rawc, 1, r.s.n);
		attach_raw(&r, aux, rawc);
		table_free(aux);
	}
	record_releases(o, o->tare, threshold_deg, &r);
	wn2 = calloc(r.n_rel, sizeof(*wn2));
	dd = calloc(r.n_rel, sizeof(*dd));
	if (!wn2 || !dd)
		cli_die(1, "out of memory");
	for (size_t k = 0; k < r.n_rel; k++) {
		struct damping_release d;
		struct ad_error err = CLI_ERROR;
		if (analyse_release(o, &r, k, &d, &err) < 0) {
			cli_warn("tare %s", err.msg);
			oscill_result_free(&d.fit);
			continue;
		}
		wn2[m] = sq_(d.fit.omega_d_rad_s) + sq_(d.fit.damping_per_s);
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
	if (m == 0)
		cli_die(2, "%s: no usable release in the tare record", o->tare);
	tr->n_releases = m;
	if (m > 1) {
		oscill_mean_stderr(wn2, m, &tr->omega_n2, &tr->omega_n2_stderr);
		oscill_mean_stderr(dd, m, &tr->damping_per_s, &tr->damping_stderr);
	} else {
		tr->omega_n2 = wn2[0];
		tr->damping_per_s = dd[0];
	}
	free(wn2);
	free(dd);
	record_free(&r);
}

static void coast_from(const struct opts *o, struct damping_coast *cd)
{
	struct series s;
	struct series_opts so = { 0 };
	struct ad_error err = CLI_ERROR;
	double rate;

	so.quantity = "angle";
	so.value_col = o->angle_col;
	so.time_col = o->time_col;
	so.value_unit = o->angle_unit;
	so.time_unit = o->time_unit;
	if (series_load(o->coast, &so, &s, &err) < 0)
		cli_die_err(&err);
	if (s.n < 32)
		cli_die(2, "%s: %zu samples: too short for a coast-down", o->coast, s.n);
	if (uniform_rate(&s, &rate, &err) < 0)
		cli_die_err(&err);
	if (oscill_coast_down(s.v, s.n, rate, &cd->fit, &err) < 0) {
		ad_error_prefix(&err, "%s", o->coast);
		cli_die_err(&err);
	}
	cd->c_mech_nms = o->inertia > 0 ? cd->fit.viscous_per_s * o->inertia : NAN;
	cd->m_f_nm = o->inertia > 0 ? cd->fit.coulomb_rad_per_s2 * o->inertia : NAN;
	series_free(&s);
}

/*
 * Dry friction shows as a Feeny-Liang Delta above three of its standard
 * errors; the viscous-model D is then inflated (reference: +25..57 % for
 * Delta = 1 % of the release) and the Feeny-Liang D is the one to use.
 */
static int coulomb_significant(const struct oscill_result *f)
{
	return f->coulomb_valid && f->coulomb_rad > 3.0 * f->coulomb_stderr_rad;
}

/* ---- per release and summary ---------------------------------------------- */

static void fill_values(const struct opts *o, const struct damping_report *rep,
			struct damping_release *d, double V, double rho)
{
	struct oscill_coeff_input in = { 0 };
	struct oscill_coeffs k;
	struct ad_error err = CLI_ERROR;
	struct damping_values *v = &d->v;
	const struct oscill_result *f = &d->fit;
	int have_i = o->inertia > 0;

	in.omega_d_rad_s = f->omega_d_rad_s;
	in.omega_d_stderr = f->omega_d_stderr_rad_s;
	in.damping_per_s = f->damping_per_s;
	in.damping_stderr = f->damping_stderr_per_s;
	in.cov_damping_omega = f->cov_damping_omega;
	in.inertia_kgm2 = have_i ? o->inertia : 1.0;
	in.inertia_stderr_kgm2 = have_i ? o->inertia_se : 0.0;
	in.airspeed_mps = isfinite(V) ? V : 0;
	in.rho_kg_m3 = rho;
	in.ref_area_m2 = o->area;
	in.ref_length_m = o->length;
	if (rep->has_tare) {
		in.has_tare = 1;
		in.tare_omega_n2 = rep->tare.omega_n2;
		in.tare_omega_n2_stderr = rep->tare.omega_n2_stderr;
		in.tare_damping_per_s = rep->tare.damping_per_s;
		in.tare_damping_stderr = rep->tare.damping_stderr;
	}
	if (rep->has_coast) {
		/* mechanical viscous damping: D_mech = c_mech / (2 I_L) = a / 2 */
		in.has_tare = 1;
		in.tare_damping_per_s = rep->coast.fit.viscous_per_s / 2;
		in.tare_damping_stderr = rep->coast.fit.viscous_stderr_per_s / 2;
	}
	if (oscill_coefficients(&in, &k, &err) < 0) {
		d->ok = 0;
		snprintf(d->error, sizeof(d->error), "release %zu at t=%.3f s: %s", d->index,
			 d->release_time_s, err.msg);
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
	v->inertia_kgm2 = have_i ? o->inertia : NAN;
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
 * its own propagated standard error.
 */
static void summarise(const struct damping_report *rep, size_t off_v, size_t off_se, double *mean,
		      double *se)
{
	double *vals = malloc((rep->n_releases + 1) * sizeof(*vals)), m, s;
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
		if (se) {
			if (off_se == (size_t)-1)
				*se = NAN;
			else
				memcpy(se, (const char *)&rep->releases[single].v + off_se, sizeof(*se));
		}
	} else {
		oscill_mean_stderr(vals, n, &m, &s);
		*mean = m;
		if (se)
			*se = s;
	}
	free(vals);
}

#define SUM(field, sefield)                                                              \
	summarise(rep, offsetof(struct damping_values, field),                           \
		  offsetof(struct damping_values, sefield), &rep->summary.field, &rep->summary.sefield)
#define SUM1(field) summarise(rep, offsetof(struct damping_values, field), (size_t)-1, \
			      &rep->summary.field, NULL)

static int analyse_all(const struct opts *o, struct record *r, struct damping_report *rep,
		       const struct ad_table *aux, int cp, int ct, const char *tunit)
{
	rep->n_releases = r->n_rel;
	rep->releases = calloc(r->n_rel, sizeof(*rep->releases));
	if (!rep->releases)
		cli_die(1, "out of memory");
	for (size_t k = 0; k < r->n_rel; k++) {
		struct damping_release *d = &rep->releases[k];
		struct ad_error err = CLI_ERROR;
		double V, rho;

		if (analyse_release(o, r, k, d, &err) < 0) {
			ad_strlcpy(d->error, err.msg, sizeof(d->error));
			continue;
		}
		air_for(o, aux, cp, ct, tunit, r->rel[k].release, r->rel[k].end, &V, &rho);
		fill_values(o, rep, d, V, rho);
		if (d->ok) {
			rep->n_ok++;
			rep->any_inconsistent |= d->fit.inconsistent;
			rep->any_coulomb |= coulomb_significant(&d->fit);
		}
	}
	if (rep->n_ok == 0)
		return -1;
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
	rep->summary.fft.damping_per_s = rep->summary.fft.damping_stderr_per_s = NAN;
	{
		/* the band from the stiffness sign and zeta (C1 via w_n^2 when I_L is unknown) */
		double c1 = isfinite(rep->summary.c1) ? rep->summary.c1 : rep->summary.natural_freq_hz;
		struct ad_error err = CLI_ERROR;
		rep->band = oscill_band(c1, rep->summary.zeta);
		if (isfinite(rep->summary.c1) &&
		    oscill_responses(rep->summary.inertia_kgm2, rep->summary.c1, rep->summary.zeta,
				     &rep->responses, &err) == 0)
			rep->has_responses = 1;
	}
	return 0;
}

static void damping_report_free(struct damping_report *rep)
{
	for (size_t k = 0; k < rep->n_releases; k++)
		oscill_result_free(&rep->releases[k].fit);
	free(rep->releases);
}

/* ---- output -------------------------------------------------------------- */

static void jnum(cJSON *o, const char *k, double v)
{
	if (isfinite(v))
		cJSON_AddNumberToObject(o, k, v);
	else
		cJSON_AddNullToObject(o, k);
}

static cJSON *jmethod(const struct damping_method_stats *m)
{
	cJSON *o = cJSON_CreateObject();
	jnum(o, "frequency_hz", m->freq_hz);
	jnum(o, "frequency_stderr_hz", m->freq_stderr_hz);
	jnum(o, "damping_rate_per_s", m->damping_per_s);
	jnum(o, "damping_rate_stderr_per_s", m->damping_stderr_per_s);
	return o;
}

static void jcoeffs(cJSON *o, const struct damping_values *v)
{
	jnum(o, "damped_frequency_hz", v->damped_freq_hz);
	jnum(o, "damped_frequency_stderr_hz", v->damped_freq_stderr_hz);
	jnum(o, "natural_frequency_hz", v->natural_freq_hz);
	jnum(o, "natural_frequency_stderr_hz", v->natural_freq_stderr_hz);
	jnum(o, "damping_rate_per_s", v->damping_per_s);
	jnum(o, "damping_rate_stderr_per_s", v->damping_stderr_per_s);
	jnum(o, "damping_ratio", v->zeta);
	jnum(o, "damping_ratio_stderr", v->zeta_stderr);
	jnum(o, "c1_nm_per_rad", v->c1);
	jnum(o, "c1_stderr_nm_per_rad", v->c1_stderr);
	jnum(o, "c2_nms_per_rad", v->c2);
	jnum(o, "c2_stderr_nms_per_rad", v->c2_stderr);
	jnum(o, "inertia_kgm2", v->inertia_kgm2);
	jnum(o, "airspeed_mps", v->airspeed_mps);
	jnum(o, "rho_kg_m3", v->rho_kg_m3);
	jnum(o, "k1_m3", v->k1);
	jnum(o, "k1_stderr_m3", v->k1_stderr);
	jnum(o, "k2_m4", v->k2);
	jnum(o, "k2_stderr_m4", v->k2_stderr);
	jnum(o, "cm_alpha_per_rad", v->cm_alpha);
	jnum(o, "cm_alpha_stderr_per_rad", v->cm_alpha_stderr);
	jnum(o, "cm_q_plus_cm_alphadot_per_rad", v->cm_q_sum);
	jnum(o, "cm_q_plus_cm_alphadot_stderr_per_rad", v->cm_q_sum_stderr);
	jnum(o, "coulomb_friction_rad", v->coulomb_rad);
	jnum(o, "coulomb_friction_stderr_rad", v->coulomb_stderr_rad);
	jnum(o, "coulomb_damping_rate_per_s", v->coulomb_damping_per_s);
	cJSON_AddItemToObject(o, "fft", jmethod(&v->fft));
	cJSON_AddItemToObject(o, "logdec", jmethod(&v->logdec));
	cJSON_AddItemToObject(o, "nls", jmethod(&v->nls));
}

static cJSON *report_json(const struct opts *o, const struct damping_report *rep)
{
	cJSON *root = cJSON_CreateObject(), *arr = cJSON_CreateArray(), *sum;

	cJSON_AddStringToObject(root, "file", o->run);
	jnum(root, "rate_hz", rep->rate_hz);
	for (size_t k = 0; k < rep->n_releases; k++) {
		const struct damping_release *d = &rep->releases[k];
		cJSON *r = cJSON_CreateObject();
		cJSON_AddNumberToObject(r, "index", (double)d->index);
		jnum(r, "release_time_s", d->release_time_s);
		jnum(r, "end_time_s", d->end_time_s);
		jnum(r, "hold_angle_deg", d->hold_angle_deg);
		if (!d->ok) {
			cJSON_AddStringToObject(r, "error", d->error);
			cJSON_AddItemToArray(arr, r);
			continue;
		}
		jnum(r, "cycles", d->fit.cycles);
		jnum(r, "snr_db", d->fit.snr_db);
		jnum(r, "residual_lag1", d->fit.residual_lag1);
		jcoeffs(r, &d->v);
		cJSON_AddBoolToObject(r, "early_late_disagree", d->fit.inconsistent);
		cJSON_AddBoolToObject(r, "coulomb_significant", coulomb_significant(&d->fit));
		cJSON_AddItemToArray(arr, r);
	}
	cJSON_AddItemToObject(root, "releases", arr);
	sum = cJSON_CreateObject();
	cJSON_AddNumberToObject(sum, "n_releases", (double)rep->n_ok);
	jcoeffs(sum, &rep->summary);
	cJSON_AddStringToObject(sum, "band", oscill_band_name(rep->band));
	cJSON_AddStringToObject(sum, "verdict", oscill_band_advice(rep->band));
	if (rep->has_responses) {
		cJSON *rs = cJSON_CreateObject();
		const struct oscill_responses *p = &rep->responses;
		if (p->has_resonance) {
			jnum(rs, "resonance_frequency_hz", p->resonance_rad_s / (2 * AD_PI));
			jnum(rs, "resonance_amplitude_ratio_rad_per_nm", p->resonance_ar_rad_per_nm);
		} else {
			cJSON_AddNullToObject(rs, "resonance_frequency_hz");
			cJSON_AddNullToObject(rs, "resonance_amplitude_ratio_rad_per_nm");
		}
		jnum(rs, "step_final_rad_per_nm", p->step_final_rad_per_nm);
		jnum(rs, "step_first_peak_rad_per_nm", p->step_peak_rad_per_nm);
		jnum(rs, "step_first_peak_time_s", p->step_peak_time_s);
		jnum(rs, "impulse_initial_rate_rad_s_per_nms", p->impulse_rate_rad_s_per_nms);
		jnum(rs, "impulse_max_yaw_rad_per_nms", p->impulse_peak_rad_per_nms);
		jnum(rs, "impulse_max_yaw_time_s", p->impulse_peak_time_s);
		cJSON_AddItemToObject(sum, "responses", rs);
	}
	cJSON_AddBoolToObject(sum, "early_late_disagree", rep->any_inconsistent);
	cJSON_AddBoolToObject(sum, "coulomb_significant", rep->any_coulomb);
	cJSON_AddItemToObject(root, "summary", sum);
	if (rep->has_tare) {
		cJSON *t = cJSON_CreateObject();
		cJSON_AddStringToObject(t, "file", o->tare);
		jnum(t, "natural_frequency_hz", sqrt(rep->tare.omega_n2) / (2 * AD_PI));
		jnum(t, "omega_n2_rad2_per_s2", rep->tare.omega_n2);
		jnum(t, "damping_rate_per_s", rep->tare.damping_per_s);
		jnum(t, "damping_rate_stderr_per_s", rep->tare.damping_stderr);
		cJSON_AddNumberToObject(t, "n_releases", (double)rep->tare.n_releases);
		cJSON_AddItemToObject(root, "tare", t);
	}
	if (rep->has_coast) {
		cJSON *t = cJSON_CreateObject();
		cJSON_AddStringToObject(t, "file", o->coast);
		jnum(t, "viscous_per_s", rep->coast.fit.viscous_per_s);
		jnum(t, "viscous_stderr_per_s", rep->coast.fit.viscous_stderr_per_s);
		jnum(t, "coulomb_rad_per_s2", rep->coast.fit.coulomb_rad_per_s2);
		jnum(t, "coulomb_stderr_rad_per_s2", rep->coast.fit.coulomb_stderr_rad_per_s2);
		jnum(t, "c_mech_nms_per_rad", rep->coast.c_mech_nms);
		jnum(t, "friction_moment_nm", rep->coast.m_f_nm);
		cJSON_AddItemToObject(root, "coast_down", t);
	}
	return root;
}

/*
 * --store: the summary's numbers, the whole --json object and the
 * provenance into the database, and I_L, K1, K2 onto the vehicle, in one
 * transaction (analysis/store.h). *id and db_path say where it went.
 */
static void store_run(const struct opts *o, const struct damping_report *rep,
		      const char *rig_name, const char *cmdline, int64_t *id, char *db_path,
		      size_t db_size)
{
	struct store_balance_run b;
	struct store_provenance p = { 0 };
	struct ad_error err = CLI_ERROR;
	struct store *st;
	cJSON *root = report_json(o, rep);
	char *txt = cJSON_PrintUnformatted(root);
	int rc;

	cJSON_Delete(root);
	if (!txt)
		cli_die(1, "out of memory");
	memset(&b, 0, sizeof(b));
	b.airspeed_mps = rep->summary.airspeed_mps;
	b.rho_kg_m3 = rep->summary.rho_kg_m3;
	b.damped_frequency_hz = rep->summary.damped_freq_hz;
	b.natural_frequency_hz = rep->summary.natural_freq_hz;
	b.damping_rate_per_s = rep->summary.damping_per_s;
	b.damping_ratio = rep->summary.zeta;
	b.damping_ratio_stderr = rep->summary.zeta_stderr;
	b.c1_nm_per_rad = rep->summary.c1;
	b.c2_nms_per_rad = rep->summary.c2;
	b.inertia_kgm2 = rep->summary.inertia_kgm2;
	b.k1_m3 = rep->summary.k1;
	b.k2_m4 = rep->summary.k2;
	b.coulomb_friction_rad = rep->summary.coulomb_rad;
	b.releases = (double)rep->n_ok;
	b.result_json = txt;
	p.run_path = o->run;
	p.command = cmdline;
	p.rig = rig_name;
	rc = store_open(o->db, &st, &err);
	if (!rc) {
		rc = store_add_balance_run(st, o->vehicle, &b, &p, 1, id, &err);
		ad_strlcpy(db_path, store_path(st), db_size);
		store_close(st);
	}
	free(txt);
	if (rc)
		cli_die_err(&err);
}

static void print_json(const struct opts *o, const struct damping_report *rep)
{
	cJSON *root = report_json(o, rep);
	char *txt = cJSON_Print(root);

	if (!txt)
		cli_die(1, "out of memory printing JSON");
	puts(txt);
	free(txt);
	cJSON_Delete(root);
}

static void pv(const char *label, double v, double se, const char *unit, const char *fmt)
{
	char a[64], b[64];
	if (!isfinite(v)) {
		printf("  %-34s (unknown)\n", label);
		return;
	}
	snprintf(a, sizeof(a), fmt, v);
	if (isfinite(se) && se > 0) {
		snprintf(b, sizeof(b), fmt, se);
		printf("  %-34s %s +- %s %s\n", label, a, b, unit);
	} else {
		printf("  %-34s %s %s\n", label, a, unit);
	}
}

static void print_values(const struct damping_values *v)
{
	pv("damped frequency f_d", v->damped_freq_hz, v->damped_freq_stderr_hz, "Hz", "%.5g");
	pv("natural frequency f_n", v->natural_freq_hz, v->natural_freq_stderr_hz, "Hz", "%.5g");
	pv("damping rate D", v->damping_per_s, v->damping_stderr_per_s, "1/s", "%.5g");
	pv("damping ratio zeta", v->zeta, v->zeta_stderr, "", "%.4g");
	pv("C1 (corrective, Ccm)", v->c1, v->c1_stderr, "N m/rad", "%.5g");
	pv("C2 (damping, Cdm)", v->c2, v->c2_stderr, "N m s/rad", "%.5g");
	pv("inertia I_L", v->inertia_kgm2, NAN, "kg m^2", "%.5g");
	pv("airspeed V", v->airspeed_mps, NAN, "m/s", "%.4g");
	pv("air density rho", v->rho_kg_m3, NAN, "kg/m^3", "%.5g");
	pv("K1 = C1 / (rho V^2 / 2)", v->k1, v->k1_stderr, "m^3", "%.5g");
	pv("K2 = C2 / (rho V / 2)", v->k2, v->k2_stderr, "m^4", "%.5g");
	if (isfinite(v->cm_alpha)) {
		pv("Cm_alpha", v->cm_alpha, v->cm_alpha_stderr, "1/rad", "%.5g");
		pv("Cm_q + Cm_alphadot", v->cm_q_sum, v->cm_q_sum_stderr, "1/rad", "%.5g");
	}
	pv("Coulomb friction Delta = M_f/C1", v->coulomb_rad * RAD2DEG, v->coulomb_stderr_rad * RAD2DEG,
	   "deg", "%.3g");
}

static void print_text(const struct opts *o, const struct damping_report *rep)
{
	printf("%s: %zu release%s, %.6g Hz sampling\n", o->run, rep->n_releases,
	       rep->n_releases == 1 ? "" : "s", rep->rate_hz);
	for (size_t k = 0; k < rep->n_releases; k++) {
		const struct damping_release *d = &rep->releases[k];
		printf("\nrelease %zu at t=%.3f s from %.2f deg", d->index, d->release_time_s,
		       d->hold_angle_deg);
		if (!d->ok) {
			printf(": %s\n", d->error);
			continue;
		}
		printf(" (%.1f cycles, %.0f dB):\n", d->fit.cycles, d->fit.snr_db);
		printf("  %-10s %12s %12s %12s %12s\n", "method", "f_d Hz", "+-", "D 1/s", "+-");
		printf("  %-10s %12.6g %12.2g %12s %12s\n", "fft", d->v.fft.freq_hz,
		       d->v.fft.freq_stderr_hz, "-", "-");
		printf("  %-10s %12.6g %12.2g %12.6g %12.2g\n", "logdec", d->v.logdec.freq_hz,
		       d->v.logdec.freq_stderr_hz, d->v.logdec.damping_per_s,
		       d->v.logdec.damping_stderr_per_s);
		printf("  %-10s %12.6g %12.2g %12.6g %12.2g\n", "nls", d->v.nls.freq_hz,
		       d->v.nls.freq_stderr_hz, d->v.nls.damping_per_s, d->v.nls.damping_stderr_per_s);
		print_values(&d->v);
		if (d->fit.residual_lag1 > 0.5)
			printf("  note: the residuals are not white (lag-1 autocorrelation %.2f): tunnel "
			       "turbulence or a model error; this release's standard errors are too "
			       "small, the scatter of several releases is the honest one\n",
			       d->fit.residual_lag1);
		if (coulomb_significant(&d->fit))
			printf("  warning: Coulomb friction Delta = %.3g +- %.2g deg is significant: the "
			       "viscous D above is inflated; the Feeny-Liang D is %.5g +- %.2g 1/s\n",
			       d->fit.coulomb_rad * RAD2DEG, d->fit.coulomb_stderr_rad * RAD2DEG,
			       d->fit.coulomb_damping_per_s, d->fit.coulomb_damping_stderr_per_s);
		if (d->fit.inconsistent)
			printf("  warning: D of the early third (%.4g +- %.2g) and of the late third "
			       "(%.4g +- %.2g) disagree: friction or a nonlinear moment\n",
			       d->fit.early_damping_per_s, d->fit.early_stderr_per_s,
			       d->fit.late_damping_per_s, d->fit.late_stderr_per_s);
	}
	printf("\nsummary over %zu release%s (mean +- standard error):\n", rep->n_ok,
	       rep->n_ok == 1 ? "" : "s");
	print_values(&rep->summary);
	if (rep->has_tare)
		printf("  tare %s: f_n %.5g Hz, D %.5g 1/s subtracted (%zu releases)\n", o->tare,
		       sqrt(rep->tare.omega_n2) / (2 * AD_PI), rep->tare.damping_per_s,
		       rep->tare.n_releases);
	if (rep->has_coast)
		printf("  coast-down %s: mechanical c %.4g N m s/rad (D %.4g 1/s subtracted), "
		       "bearing friction %.4g N m\n",
		       o->coast, rep->coast.c_mech_nms, rep->coast.fit.viscous_per_s / 2,
		       rep->coast.m_f_nm);
	if (rep->has_responses) {
		const struct oscill_responses *p = &rep->responses;
		printf("\nresponses (seed 001):\n");
		if (p->has_resonance)
			printf("  resonance at %.4g Hz, amplitude ratio %.4g rad per N m\n",
			       p->resonance_rad_s / (2 * AD_PI), p->resonance_ar_rad_per_nm);
		else
			printf("  no resonance (zeta >= 0.7071)\n");
		printf("  step of 1 mN m: first peak %.4g deg at %.3g s (settles at %.4g deg)\n",
		       1e-3 * p->step_peak_rad_per_nm * RAD2DEG, p->step_peak_time_s,
		       1e-3 * p->step_final_rad_per_nm * RAD2DEG);
		printf("  impulse of 1 mN m s: initial rate %.4g deg/s, max yaw %.4g deg at %.3g s\n",
		       1e-3 * p->impulse_rate_rad_s_per_nms * RAD2DEG,
		       1e-3 * p->impulse_peak_rad_per_nms * RAD2DEG, p->impulse_peak_time_s);
	}
	printf("\nverdict: %s\n", oscill_band_advice(rep->band));
}

/* ---- plot ----------------------------------------------------------------- */

static void make_plot(const struct opts *o, const struct record *r, const struct damping_report *rep)
{
	size_t k = (size_t)(o->plot_release - 1);
	const struct damping_release *d;
	const struct oscill_release *rel;
	struct plot *p = NULL;
	struct ad_error err = CLI_ERROR;
	const char *f1, *f2, *f3;
	double *rows = NULL, *freq = NULL, *amp = NULL, *sp = NULL;
	size_t n, nb, m = 0;

	if (k >= rep->n_releases || !rep->releases[k].ok)
		cli_die(2, "--plot-release %d: no such analysed release (%zu found)", o->plot_release,
			rep->n_releases);
	d = &rep->releases[k];
	rel = &r->rel[k];
	n = rel->end - rel->release;
	rows = malloc(n * 5 * sizeof(*rows));
	if (!rows)
		cli_die(1, "out of memory");
	for (size_t i = 0; i < n; i++) {
		double t = (double)i / r->rate, e = d->fit.amplitude_rad * exp(-d->fit.damping_per_s * t);
		double c = d->fit.offset_rad + d->fit.drift_rad_per_s * t;
		double fit = e * sin(d->fit.omega_d_rad_s * t + d->fit.phase_rad) + c;
		double x = r->s.v[rel->release + i];
		rows[5 * i] = t;
		rows[5 * i + 1] = x * RAD2DEG;
		rows[5 * i + 2] = fit * RAD2DEG;
		rows[5 * i + 3] = (c + e) * RAD2DEG;
		rows[5 * i + 4] = (x - fit) * RAD2DEG;
	}
	if (spectrum_amplitude(r->s.v + rel->release, n, r->rate, SPECTRUM_RECT, 8, &freq, &amp, &nb,
			       &err) < 0)
		cli_die_err(&err);
	sp = malloc(nb * 2 * sizeof(*sp));
	if (!sp)
		cli_die(1, "out of memory");
	for (size_t i = 0; i < nb && freq[i] <= 4 * d->v.fft.freq_hz; i++, m++) {
		sp[2 * m] = freq[i];
		sp[2 * m + 1] = amp[i] * RAD2DEG;
	}
	if (plot_new(o->plot, &p, &err) < 0 || plot_data(p, rows, n, 5, &f1, &err) < 0 ||
	    plot_data(p, sp, m, 2, &f2, &err) < 0)
		cli_die_err(&err);
	{
		double pk[2] = { d->v.fft.freq_hz, 0 };
		for (size_t i = 0; i < m; i++)
			if (sp[2 * i + 1] > pk[1])
				pk[1] = sp[2 * i + 1];
		if (plot_data(p, pk, 1, 2, &f3, &err) < 0)
			cli_die_err(&err);
	}
	plot_cmd(p, "set multiplot layout 3,1 title '%s, release %zu: f_d %.4f Hz, D %.4f 1/s, zeta %.4f'",
		 o->run, d->index, d->v.damped_freq_hz, d->v.damping_per_s, d->v.zeta);
	plot_cmd(p, "set xlabel 'time after release (s)'; set ylabel 'angle (deg)'; set grid");
	plot_cmd(p, "plot '%s' using 1:2 with lines title 'angle', '%s' using 1:3 with lines title 'NLS fit', "
		    "'%s' using 1:4 with lines dt 2 title 'envelope c + A e^{-Dt}'", f1, f1, f1);
	plot_cmd(p, "set xlabel 'frequency (Hz)'; set ylabel 'amplitude (deg)'");
	plot_cmd(p, "plot '%s' using 1:2 with lines title 'spectrum (8x zero-padded)', '%s' using 1:2 "
		    "with impulses lw 2 title sprintf('FFT peak %%.4f Hz', %.8g)", f2, f3, d->v.fft.freq_hz);
	plot_cmd(p, "set xlabel 'time after release (s)'; set ylabel 'residual (deg)'");
	plot_cmd(p, "plot '%s' using 1:5 with lines title 'angle - fit'", f1);
	plot_cmd(p, "unset multiplot");
	if (plot_render(p, &err) < 0) {
		if (err.code == AD_ERR_EXTERNAL)
			cli_warn("%s", err.msg);
		else
			cli_die_err(&err);
	}
	plot_free(p);
	free(rows);
	free(sp);
	free(freq);
	free(amp);
}

/* ---- main ------------------------------------------------------------------ */

int cmd_damping(int argc, char **argv)
{
	enum {
		O_RIG = 256, O_INERTIA, O_INERTIA_SE, O_AIRSPEED, O_RHO, O_PRESSURE, O_AREA, O_LENGTH,
		O_TARE, O_COAST, O_ACOL, O_TCOL, O_AUNIT, O_TUNIT, O_THR, O_HOLD, O_DRIFT, O_PLOT,
		O_PLOTREL, O_JSON, O_STORE, O_VEHICLE, O_DB,
	};
	static const struct option lo[] = {
		{ "rig", required_argument, NULL, O_RIG },
		{ "inertia", required_argument, NULL, O_INERTIA },
		{ "inertia-stderr", required_argument, NULL, O_INERTIA_SE },
		{ "airspeed", required_argument, NULL, O_AIRSPEED },
		{ "rho", required_argument, NULL, O_RHO },
		{ "pressure", required_argument, NULL, O_PRESSURE },
		{ "ref-area", required_argument, NULL, O_AREA },
		{ "ref-length", required_argument, NULL, O_LENGTH },
		{ "tare", required_argument, NULL, O_TARE },
		{ "coast-down", required_argument, NULL, O_COAST },
		{ "angle-column", required_argument, NULL, O_ACOL },
		{ "time-column", required_argument, NULL, O_TCOL },
		{ "angle-unit", required_argument, NULL, O_AUNIT },
		{ "time-unit", required_argument, NULL, O_TUNIT },
		{ "threshold", required_argument, NULL, O_THR },
		{ "min-hold", required_argument, NULL, O_HOLD },
		{ "drift", no_argument, NULL, O_DRIFT },
		{ "plot", required_argument, NULL, O_PLOT },
		{ "plot-release", required_argument, NULL, O_PLOTREL },
		{ "json", no_argument, NULL, O_JSON },
		{ "store", no_argument, NULL, O_STORE },
		{ "vehicle", required_argument, NULL, O_VEHICLE },
		{ "db", required_argument, NULL, O_DB },
		{ "verbose", no_argument, NULL, 'v' },
		{ NULL, 0, NULL, 0 },
	};
	struct opts o = { 0 };
	struct rig rig;
	struct record r;
	struct damping_report rep;
	int c, have_rig = 0;
	double threshold_deg;
	char cmdline[2048] = "aerodaq", db_path[4096] = "";
	int64_t run_id = 0;

	/* the command line as typed (getopt permutes argv), for --store */
	for (int i = 0; i < argc; i++) {
		size_t l = strlen(cmdline);
		snprintf(cmdline + l, sizeof(cmdline) - l, strpbrk(argv[i], " \t\"$") ? " '%s'" : " %s",
			 argv[i]);
	}
	o.inertia = -1;
	o.airspeed = -1;
	o.pressure = DAMPING_DEFAULT_PRESSURE_PA;
	o.plot_release = 1;
	while ((c = getopt_long(argc, argv, "v", lo, NULL)) != -1) {
		switch (c) {
		case O_RIG: o.rig = optarg; break;
		case O_INERTIA: o.inertia = cli_double("--inertia", optarg, 1e-9, 1e3); break;
		case O_INERTIA_SE: o.inertia_se = cli_double("--inertia-stderr", optarg, 0, 1e3); break;
		case O_AIRSPEED: o.airspeed = cli_double("--airspeed", optarg, 0, 1000); break;
		case O_RHO: o.rho = cli_double("--rho", optarg, 1e-3, 100); break;
		case O_PRESSURE: o.pressure = cli_double("--pressure", optarg, 100, 1e7); break;
		case O_AREA: o.area = cli_double("--ref-area", optarg, 1e-9, 100); break;
		case O_LENGTH: o.length = cli_double("--ref-length", optarg, 1e-6, 100); break;
		case O_TARE: o.tare = optarg; break;
		case O_COAST: o.coast = optarg; break;
		case O_ACOL: o.angle_col = optarg; break;
		case O_TCOL: o.time_col = optarg; break;
		case O_AUNIT:
			if (strcmp(optarg, "deg") != 0 && strcmp(optarg, "rad") != 0)
				cli_usage_error("--angle-unit: expected deg or rad, got '%s'", optarg);
			o.angle_unit = optarg;
			break;
		case O_TUNIT: o.time_unit = optarg; break;
		case O_THR: o.threshold_deg = cli_double("--threshold", optarg, 0.01, 45); break;
		case O_HOLD: o.min_hold = cli_double("--min-hold", optarg, 0.01, 60); break;
		case O_DRIFT: o.drift = 1; break;
		case O_PLOT: o.plot = optarg; break;
		case O_PLOTREL: o.plot_release = (int)cli_long("--plot-release", optarg, 1, 100000); break;
		case O_JSON: o.json = 1; break;
		case O_STORE: o.store = 1; break;
		case O_VEHICLE: o.vehicle = optarg; break;
		case O_DB: o.db = optarg; break;
		case 'v': o.verbose = 1; break;
		default: cli_usage_error("unknown option");
		}
	}
	if (optind != argc - 1)
		cli_usage_error("expected one RUN file, got %d", argc - optind);
	if (o.store != (o.vehicle != NULL))
		cli_usage_error("--store and --vehicle NAME go together");
	if (o.db && !o.store)
		cli_usage_error("--db is the database of --store; give --store --vehicle NAME too");
	if (o.tare && o.coast)
		cli_usage_error("--tare and --coast-down both remove the mechanical damping: give one "
				"(docs/balance.md, \"Tare\")");
	o.run = argv[optind];
	cli_install_log(o.verbose);

	/* the record first (its rig_file), then the rig for the [balance] values */
	record_read(&o, o.run, &r);
	load_rig_for(o.rig, r.s.table, &rig, &have_rig);
	if (have_rig && rig.balance.present) {
		if (o.inertia < 0 && rig.balance.inertia_kgm2 > 0)
			o.inertia = rig.balance.inertia_kgm2;
		if (o.area <= 0)
			o.area = rig.balance.ref_area_m2;
		if (o.length <= 0)
			o.length = rig.balance.ref_length_m;
	}
	threshold_deg = o.threshold_deg > 0 ? o.threshold_deg
		      : have_rig && rig.balance.present && rig.balance.release_threshold_deg > 0
			      ? rig.balance.release_threshold_deg
			      : DAMPING_DEFAULT_THRESHOLD_DEG;
	if (o.inertia < 0)
		cli_warn("no inertia (give --inertia KGM2, or a rig with [balance] inertia_kgm2; "
			"'aerodaq inertia' measures it): C1, C2, K1, K2 not computed");

	record_releases(&o, o.run, threshold_deg, &r);
	memset(&rep, 0, sizeof(rep));
	rep.rate_hz = r.rate;
	if (o.tare) {
		tare_from(&o, threshold_deg, &rep.tare);
		rep.has_tare = 1;
	}
	if (o.coast) {
		coast_from(&o, &rep.coast);
		rep.has_coast = 1;
	}
	{
		static const char *const psuf[] = { "_pa", NULL };
		static const char *const tsuf[] = { "_degc", "_c", "_k", NULL };
		const char *pname = have_rig ? rig.balance.pitot_channel : NULL;
		const char *tname = have_rig ? rig.balance.temperature_channel : NULL;
		struct ad_table *aux = NULL;
		int cp = find_column(r.s.table, pname, "pressure", psuf);
		int ct = find_column(r.s.table, tname, "temperature", tsuf);
		const char *tunit = "degC";

		if (ct >= 0) {
			const struct runfile_channel *tch =
				runfile_channel_of_column(r.s.table, r.s.table->col_names[ct]);
			const struct ad_unit *u;
			char base[64];
			if (tch && (tch->have & RUNFILE_HAVE_UNIT))
				tunit = tch->unit;
			else if (ad_unit_split_column(r.s.table->col_names[ct], base, sizeof(base), &u) &&
				 u->quantity == AD_Q_TEMPERATURE)
				tunit = u->symbol;
		}
		/* raw counts, pitot and temperature: one more, narrow read of the file */
		{
			char pcol[64] = "", tcol[64] = "";
			const char *names[3];
			const char *rawc = raw_column_name(&r, &r.maxdata);
			if (cp >= 0)
				ad_strlcpy(pcol, r.s.table->col_names[cp], sizeof(pcol));
			if (ct >= 0)
				ad_strlcpy(tcol, r.s.table->col_names[ct], sizeof(tcol));
			names[0] = rawc;
			names[1] = cp >= 0 ? pcol : NULL;
			names[2] = ct >= 0 ? tcol : NULL;
			aux = read_aux(o.run, names, 3, r.s.n);
			attach_raw(&r, aux, rawc);
			cp = cp >= 0 ? table_column(aux, pcol) : -1;
			ct = ct >= 0 ? table_column(aux, tcol) : -1;
		}
		if (o.airspeed < 0 && cp < 0)
			cli_warn("%s: no pitot column and no --airspeed: K1, K2 not computed", o.run);
		if (analyse_all(&o, &r, &rep, aux, cp, ct, tunit) < 0) {
			for (size_t k = 0; k < rep.n_releases; k++)
				fprintf(stderr, "aerodaq damping: %s\n", rep.releases[k].error);
			cli_die(2, "%s: no release could be analysed (%zu found)", o.run, rep.n_releases);
		}
		table_free(aux);
	}
	if (o.store)
		store_run(&o, &rep, have_rig ? rig.name : NULL, cmdline, &run_id, db_path,
			  sizeof(db_path));
	if (o.json)
		print_json(&o, &rep);
	else
		print_text(&o, &rep);
	if (o.store && !o.json)
		printf("\nstored as balance run #%lld of %s in %s (I_L, K1, K2 written to the "
		       "vehicle)\n", (long long)run_id, o.vehicle, db_path);
	if (o.plot)
		make_plot(&o, &r, &rep);
	damping_report_free(&rep);
	record_free(&r);
	return 0;
}

AD_COMMAND(damping, "C1, C2, damping ratio and natural frequency from balance releases");
