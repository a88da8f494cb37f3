/*
 * cmd_damping.c - `aerodaq damping RUN`: C1, C2, damping ratio and natural
 * frequency of a model on a yaw/damping balance from its free decays. The
 * analysis is analysis/damping.h (formulas in docs/stability.md); this
 * file reads the records and the rig, calls it, prints, stores and plots.
 */
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include <cjson/cJSON.h>

#include "analysis/cmd/cli.h"
#include "analysis/damping.h"
#include "analysis/db/store.h"
#include "analysis/plot.h"
#include "analysis/spectrum.h"
#include "common/format/rig.h"
#include "common/format/series.h"
#include "common/log.h"
#include "common/units.h"
#include "common/util.h"

int cmd_damping(int argc, char **argv);

struct opts {
	const char *run_path, *rig, *tare_path, *coast_path, *plot;
	const char *angle_col, *time_col, *angle_unit, *time_unit;
	struct damping_options an;	/* I_L, air, reference, drift: the analysis' options */
	double threshold_deg, min_hold;
	long plot_release;
	int json, verbose;
	int store;			/* --store --vehicle NAME [--db PATH] */
	const char *vehicle, *db;
};

#define OFF(f) offsetof(struct opts, f)

static const struct cli_opt damping_opts[] = {
	{ .name = "rig", .type = CLI_STRING, .off = OFF(rig), .arg = "FILE",
	  .help = "rig with a [balance] section (default: the run's rig_file)" },
	{ .name = "inertia-kgm2", .type = CLI_NUMBER, .unit = "kg m^2", .min = 1e-9, .max = 1e3,
	  .off = OFF(an.inertia_kgm2), .arg = "KGM2", .alias = { { "inertia" } },
	  .help = "I_L of model plus balance (else the rig's inertia_kgm2)" },
	{ .name = "inertia-stderr-kgm2", .type = CLI_NUMBER, .unit = "kg m^2", .min = 0, .max = 1e3,
	  .off = OFF(an.inertia_stderr_kgm2), .arg = "KGM2", .alias = { { "inertia-stderr" } },
	  .help = "its standard uncertainty (propagated)" },
	{ .name = "airspeed-mps", .type = CLI_NUMBER, .unit = "m/s", .min = 0, .max = 1000,
	  .off = OFF(an.airspeed_mps), .arg = "MPS", .alias = { { "airspeed" } },
	  .help = "tunnel airspeed (else from the pitot channel)" },
	{ .name = "rho-kg-m3", .type = CLI_NUMBER, .unit = "kg/m^3", .min = 1e-3, .max = 100,
	  .off = OFF(an.rho_kg_m3), .arg = "KGM3", .alias = { { "rho" } },
	  .help = "air density (else p / (R T) from --pressure-pa and the temperature channel, "
		  "or 15 degC)" },
	{ .name = "pressure-pa", .type = CLI_NUMBER, .unit = "Pa", .min = 100, .max = 1e7,
	  .def = "101325", .off = OFF(an.pressure_pa), .arg = "PA", .alias = { { "pressure" } },
	  .help = "static pressure for the density" },
	{ .name = "ref-area-m2", .type = CLI_NUMBER, .unit = "m^2", .min = 1e-9, .max = 100,
	  .off = OFF(an.ref_area_m2), .arg = "M2", .alias = { { "ref-area" } },
	  .help = "reference area, for Cm_alpha and Cm_q + Cm_alphadot (else the rig's)" },
	{ .name = "ref-length-m", .type = CLI_NUMBER, .unit = "m", .min = 1e-6, .max = 100,
	  .off = OFF(an.ref_length_m), .arg = "M", .alias = { { "ref-length" } },
	  .help = "reference length, for the same (else the rig's)" },
	{ .name = "tare", .type = CLI_STRING, .off = OFF(tare_path), .arg = "RUN", .group = 1,
	  .help = "wind-off record with a spring: subtract its stiffness and damping" },
	{ .name = "coast-down", .type = CLI_STRING, .off = OFF(coast_path), .arg = "RUN", .group = 1,
	  .help = "wind-off spin-down: subtract the mechanical viscous damping, report the "
		  "bearing's Coulomb moment" },
	CLI_OPTS_ANGLE_RECORD(struct opts),
	{ .name = "threshold-deg", .type = CLI_NUMBER, .unit = "deg", .min = 0.01, .max = 45,
	  .off = OFF(threshold_deg), .arg = "DEG", .alias = { { "threshold" } },
	  .help = "a hold is at least this far from rest (else the rig's, else 3)" },
	{ .name = "min-hold-s", .type = CLI_NUMBER, .unit = "s", .min = 0.01, .max = 60,
	  .off = OFF(min_hold), .arg = "S", .alias = { { "min-hold" } },
	  .help = "shortest hold that counts (0.3)" },
	{ .name = "drift", .type = CLI_FLAG, .off = OFF(an.fit_drift),
	  .help = "fit a linear drift as well as the offset" },
	{ .name = "plot", .type = CLI_CUSTOM, .parse = cli_parse_plot, .off = OFF(plot), .arg = "OUT",
	  .help = "decay + fit, spectrum, residuals (.png .svg .pdf .txt)" },
	{ .name = "plot-release", .type = CLI_INTEGER, .min = 1, .max = 100000, .def = "1",
	  .off = OFF(plot_release), .arg = "N", .help = "which release to plot" },
	{ .name = "json", .type = CLI_FLAG, .off = OFF(json), .help = "one JSON object on stdout" },
	{ .name = "store", .type = CLI_FLAG, .off = OFF(store),
	  .help = "store the run in the database and write I_L, K1, K2 onto the vehicle "
		  "(needs --vehicle)" },
	{ .name = "vehicle", .type = CLI_STRING, .off = OFF(vehicle), .arg = "NAME",
	  .help = "--store: the vehicle the model is" },
	{ .name = "db", .type = CLI_STRING, .off = OFF(db), .arg = "PATH",
	  .help = "--store: database (default $AERODAQ_DB, ~/.local/share/aerodaq/aerodaq.db)" },
	{ .name = "verbose", .short_name = 'v', .type = CLI_FLAG, .off = OFF(verbose),
	  .help = "more messages" },
};

static const struct cli_group damping_groups[] = {
	{ 1, NULL, 0, "both remove the mechanical damping: docs/balance.md, \"7. Tare\"" },
};

static const struct cli_spec spec_damping = {
	.name = "damping",
	.usage = "damping [OPTIONS] RUN",
	.about = "Finds each release in a balance record (run file, or CSV/TSV with time and\n"
		 "angle columns) and reports, per release and as mean +- standard error,\n"
		 "the damped and natural frequency, damping rate D, damping ratio zeta,\n"
		 "C1 = I_L (w_d^2 + D^2) (OpenRocket Ccm), C2 = 2 I_L D (Cdm), K1, K2,\n"
		 "Cm_alpha and Cm_q + Cm_alphadot, Coulomb friction, Mandell's responses and\n"
		 "OpenRocket's damping bands. Frequency by FFT, damping by logarithmic\n"
		 "decrement, and the headline numbers by nonlinear least squares.\n",
	.epilog = "A plot that cannot be made (no gnuplot) is a warning: the numbers are\n"
		  "printed, the script and data are kept, and the exit status is 1.\n"
		  "Exit status: 0 ok, 1 failure, 2 bad input (no release, clipped sensor,\n"
		  "overdamped or too short decay, malformed file).\n",
	.args = "RUN", .min_args = 1, .max_args = 1, .args_missing = "expected one RUN file",
	.opts = CLI_TABLE(damping_opts),
	.groups = CLI_TABLE(damping_groups),
};

/* ---- records: reading them (the analysis is analysis/damping.h) --------- */

/* A record read from a file: the series owning the arrays, and the analysis' view. */
struct record {
	struct series s;
	struct damping_record d;
	double *raw;		/* the angle's raw ADC counts, when the run file has them */
	double maxdata;
};

/* The rig of --rig, else the run's rig_file if it is here; 0 or the exit status. */
static int load_rig_for(const char *path, const struct ad_table *t, struct rig *rig, int *have)
{
	struct ad_error err = CLI_ERROR;
	const char *rp = path ? path : table_meta(t, "rig_file");
	struct stat st;

	*have = 0;
	if (!rp)
		return 0;
	if (!path && stat(rp, &st) != 0) {
		cli_info("the run's rig %s is not here; give --rig for its [balance] values", rp);
		return 0;
	}
	if (rig_load(rp, rig, &err) < 0) {
		if (path)
			return cli_fail_err(&err);
		cli_warn("%s (the run's rig): %s", rp, err.msg);
		return 0;
	}
	*have = 1;
	return 0;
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
 * for a column not wanted. *aux stays NULL if none is wanted.
 */
static int read_aux(const char *path, const char *const *names, size_t n, size_t n_rows,
		    struct ad_table **aux, struct ad_error *err)
{
	const char *cols[4];
	size_t nc = 0;
	struct table_read_opts to = { 0 };
	int rc;

	*aux = NULL;
	for (size_t i = 0; i < n; i++)
		if (names[i])
			cols[nc++] = names[i];
	if (!nc)
		return 0;
	to.columns = cols;
	to.n_columns = nc;
	if ((rc = table_read(path, &to, aux, err)) < 0)
		return rc;
	if ((*aux)->n_rows != n_rows)
		return ad_error_set(err, AD_ERR_FORMAT, "%s: %zu rows in the second read for %zu in the first",
				    path, (*aux)->n_rows, n_rows);
	return 0;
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

/* The record of path with the command's column and unit options. */
static int record_read(const struct opts *o, const char *path, struct record *r,
		       struct ad_error *err)
{
	struct series_opts so = { 0 };
	int rc;

	memset(r, 0, sizeof(*r));
	so.quantity = "angle";
	so.value_col = o->angle_col;
	so.time_col = o->time_col;
	so.value_unit = o->angle_unit;
	so.time_unit = o->time_unit;
	if ((rc = series_load(path, &so, &r->s, err)) < 0)
		return rc;
	return damping_record_init(&r->d, path, r->s.t_s, r->s.v, r->s.n, err);
}

/* The raw counts beside the angle (a clipped sensor shows in them). */
static int record_raw(const char *path, struct record *r, struct ad_error *err)
{
	const char *rawc = raw_column_name(r, &r->maxdata);
	struct ad_table *aux = NULL;
	int rc = read_aux(path, &rawc, 1, r->s.n, &aux, err);

	if (rc == 0)
		attach_raw(r, aux, rawc);
	table_free(aux);
	r->d.raw = r->raw;
	r->d.maxdata = r->maxdata;
	return rc;
}

/* Its releases; none is a usage error with what to try. 0 or the exit status. */
static int record_releases(const struct opts *o, double threshold_deg, struct record *r)
{
	struct ad_error err = CLI_ERROR;

	if (damping_find_releases(&r->d, threshold_deg, o->min_hold, &err) < 0)
		return cli_fail_err(&err);
	if (r->d.n_rel == 0)
		return cli_fail(2,
				"%s: no release found: the angle is never held still (%.2g s) at least %.3g deg "
				"away from rest (range %.3g .. %.3g deg); check --angle-column/--angle-unit, "
				"or lower --threshold-deg / --min-hold-s",
				r->d.name, o->min_hold > 0 ? o->min_hold : DAMPING_DEFAULT_MIN_HOLD_S,
				threshold_deg, r->d.min_rad * AD_DEG_PER_RAD, r->d.max_rad * AD_DEG_PER_RAD);
	return 0;
}

static void record_free(struct record *r)
{
	damping_record_free(&r->d);
	free(r->raw);
	series_free(&r->s);
}

/* --tare: the wind-off record's stiffness and damping; 0 or the exit status. */
static int tare_from(const struct opts *o, const struct damping_options *dop,
		     double threshold_deg, struct damping_tare *tr)
{
	struct record r;
	struct ad_error err = CLI_ERROR;
	int rc;

	if ((rc = record_read(o, o->tare_path, &r, &err)) || (rc = record_raw(o->tare_path, &r, &err)))
		rc = cli_fail_err(&err);
	else if ((rc = record_releases(o, threshold_deg, &r)) == 0 && damping_tare_of(&r.d, dop, tr, &err))
		rc = cli_fail_err(&err);
	record_free(&r);
	return rc;
}

/* --coast-down: the bearing's viscous and Coulomb terms; 0 or the exit status. */
static int coast_from(const struct opts *o, struct damping_coast *cd)
{
	struct record r;
	struct ad_error err = CLI_ERROR;
	int rc = 0;

	if (record_read(o, o->coast_path, &r, &err) ||
	    damping_coast_of(&r.d, o->an.inertia_kgm2 > 0 ? o->an.inertia_kgm2 : 0, cd, &err))
		rc = cli_fail_err(&err);
	record_free(&r);
	return rc;
}

/*
 * The run's pitot and temperature columns (the rig's channels, else by
 * quantity or suffix) and the angle's raw counts, in one narrow read into
 * *aux; air points into it.
 */
static int air_columns(const struct opts *o, const struct rig *rig, int have_rig,
		       struct record *r, struct ad_table **aux, struct damping_air *air,
		       struct ad_error *err)
{
	static const char *const psuf[] = { "_pa", NULL };
	static const char *const tsuf[] = { "_degc", "_c", "_k", NULL };
	const char *pname = have_rig ? rig->balance.pitot_channel : NULL;
	const char *tname = have_rig ? rig->balance.temperature_channel : NULL;
	int cp = find_column(r->s.table, pname, "pressure", psuf);
	int ct = find_column(r->s.table, tname, "temperature", tsuf);
	char pcol[64] = "", tcol[64] = "";
	const char *names[3], *rawc = raw_column_name(r, &r->maxdata);
	int rc;

	memset(air, 0, sizeof(*air));
	if (ct >= 0) {
		/* the column's unit: its run-file channel's, else its header's (common/units.h) */
		const char *ln = r->s.table->col_names[ct];
		const struct runfile_channel *tch = runfile_channel_of_column(r->s.table, ln);
		const struct ad_unit *u = NULL;
		char base[64];
		if (tch && (tch->have & RUNFILE_HAVE_UNIT))
			u = ad_unit_find(tch->unit, AD_Q_TEMPERATURE);
		else
			ad_unit_split_column(ln, base, sizeof(base), &u);
		air->temperature_kelvin = u && u == ad_unit_si(AD_Q_TEMPERATURE);
		ad_strlcpy(tcol, ln, sizeof(tcol));
	}
	if (cp >= 0)
		ad_strlcpy(pcol, r->s.table->col_names[cp], sizeof(pcol));
	names[0] = rawc;
	names[1] = cp >= 0 ? pcol : NULL;
	names[2] = ct >= 0 ? tcol : NULL;
	if ((rc = read_aux(o->run_path, names, 3, r->s.n, aux, err)))
		return rc;
	attach_raw(r, *aux, rawc);
	r->d.raw = r->raw;
	r->d.maxdata = r->maxdata;
	cp = cp >= 0 ? table_column(*aux, pcol) : -1;
	ct = ct >= 0 ? table_column(*aux, tcol) : -1;
	air->pitot_pa = cp >= 0 ? (*aux)->cols[cp] : NULL;
	air->temperature = ct >= 0 ? (*aux)->cols[ct] : NULL;
	if (o->an.airspeed_mps < 0 && !air->pitot_pa)
		cli_warn("%s: no pitot column and no --airspeed-mps: K1, K2 not computed", o->run_path);
	return 0;
}

/* ---- output -------------------------------------------------------------- */

static cJSON *jmethod(const struct damping_method_stats *m)
{
	cJSON *o = cJSON_CreateObject();
	cli_json_num(o, "frequency_hz", m->freq_hz);
	cli_json_num(o, "frequency_stderr_hz", m->freq_stderr_hz);
	cli_json_num(o, "damping_rate_per_s", m->damping_per_s);
	cli_json_num(o, "damping_rate_stderr_per_s", m->damping_stderr_per_s);
	return o;
}

static void jcoeffs(cJSON *o, const struct damping_values *v)
{
	cli_json_num(o, "damped_frequency_hz", v->damped_freq_hz);
	cli_json_num(o, "damped_frequency_stderr_hz", v->damped_freq_stderr_hz);
	cli_json_num(o, "natural_frequency_hz", v->natural_freq_hz);
	cli_json_num(o, "natural_frequency_stderr_hz", v->natural_freq_stderr_hz);
	cli_json_num(o, "damping_rate_per_s", v->damping_per_s);
	cli_json_num(o, "damping_rate_stderr_per_s", v->damping_stderr_per_s);
	cli_json_num(o, "damping_ratio", v->zeta);
	cli_json_num(o, "damping_ratio_stderr", v->zeta_stderr);
	cli_json_num(o, "c1_nm_per_rad", v->c1);
	cli_json_num(o, "c1_stderr_nm_per_rad", v->c1_stderr);
	cli_json_num(o, "c2_nms_per_rad", v->c2);
	cli_json_num(o, "c2_stderr_nms_per_rad", v->c2_stderr);
	cli_json_num(o, "inertia_kgm2", v->inertia_kgm2);
	cli_json_num(o, "airspeed_mps", v->airspeed_mps);
	cli_json_num(o, "rho_kg_m3", v->rho_kg_m3);
	cli_json_num(o, "k1_m3", v->k1);
	cli_json_num(o, "k1_stderr_m3", v->k1_stderr);
	cli_json_num(o, "k2_m4", v->k2);
	cli_json_num(o, "k2_stderr_m4", v->k2_stderr);
	cli_json_num(o, "cm_alpha_per_rad", v->cm_alpha);
	cli_json_num(o, "cm_alpha_stderr_per_rad", v->cm_alpha_stderr);
	cli_json_num(o, "cm_q_plus_cm_alphadot_per_rad", v->cm_q_sum);
	cli_json_num(o, "cm_q_plus_cm_alphadot_stderr_per_rad", v->cm_q_sum_stderr);
	cli_json_num(o, "coulomb_friction_rad", v->coulomb_rad);
	cli_json_num(o, "coulomb_friction_stderr_rad", v->coulomb_stderr_rad);
	cli_json_num(o, "coulomb_damping_rate_per_s", v->coulomb_damping_per_s);
	cJSON_AddItemToObject(o, "fft", jmethod(&v->fft));
	cJSON_AddItemToObject(o, "logdec", jmethod(&v->logdec));
	cJSON_AddItemToObject(o, "nls", jmethod(&v->nls));
}

static cJSON *report_json(const struct opts *o, const struct damping_report *rep)
{
	cJSON *root = cJSON_CreateObject(), *arr = cJSON_CreateArray(), *sum;

	cJSON_AddStringToObject(root, "file", o->run_path);
	cli_json_num(root, "rate_hz", rep->rate_hz);
	for (size_t k = 0; k < rep->n_releases; k++) {
		const struct damping_release *d = &rep->releases[k];
		cJSON *r = cJSON_CreateObject();
		cJSON_AddNumberToObject(r, "index", (double)d->index);
		cli_json_num(r, "release_time_s", d->release_time_s);
		cli_json_num(r, "end_time_s", d->end_time_s);
		cli_json_num(r, "hold_angle_deg", d->hold_angle_deg);
		if (!d->ok) {
			cJSON_AddStringToObject(r, "error", d->error);
			cJSON_AddItemToArray(arr, r);
			continue;
		}
		cli_json_num(r, "cycles", d->fit.cycles);
		cli_json_num(r, "snr_db", d->fit.snr_db);
		cli_json_num(r, "residual_lag1", d->fit.residual_lag1);
		jcoeffs(r, &d->v);
		cJSON_AddBoolToObject(r, "early_late_disagree", d->fit.inconsistent);
		cJSON_AddBoolToObject(r, "coulomb_significant", damping_coulomb_significant(&d->fit));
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
			cli_json_num(rs, "resonance_frequency_hz", p->resonance_rad_s / (2 * AD_PI));
			cli_json_num(rs, "resonance_amplitude_ratio_rad_per_nm", p->resonance_ar_rad_per_nm);
		} else {
			cJSON_AddNullToObject(rs, "resonance_frequency_hz");
			cJSON_AddNullToObject(rs, "resonance_amplitude_ratio_rad_per_nm");
		}
		cli_json_num(rs, "step_final_rad_per_nm", p->step_final_rad_per_nm);
		cli_json_num(rs, "step_first_peak_rad_per_nm", p->step_peak_rad_per_nm);
		cli_json_num(rs, "step_first_peak_time_s", p->step_peak_time_s);
		cli_json_num(rs, "impulse_initial_rate_rad_s_per_nms", p->impulse_rate_rad_s_per_nms);
		cli_json_num(rs, "impulse_max_yaw_rad_per_nms", p->impulse_peak_rad_per_nms);
		cli_json_num(rs, "impulse_max_yaw_time_s", p->impulse_peak_time_s);
		cJSON_AddItemToObject(sum, "responses", rs);
	}
	cJSON_AddBoolToObject(sum, "early_late_disagree", rep->any_inconsistent);
	cJSON_AddBoolToObject(sum, "coulomb_significant", rep->any_coulomb);
	cJSON_AddItemToObject(root, "summary", sum);
	if (rep->has_tare) {
		cJSON *t = cJSON_CreateObject();
		cJSON_AddStringToObject(t, "file", o->tare_path);
		cli_json_num(t, "natural_frequency_hz", sqrt(rep->tare.omega_n2) / (2 * AD_PI));
		cli_json_num(t, "omega_n2_rad2_per_s2", rep->tare.omega_n2);
		cli_json_num(t, "damping_rate_per_s", rep->tare.damping_per_s);
		cli_json_num(t, "damping_rate_stderr_per_s", rep->tare.damping_stderr);
		cJSON_AddNumberToObject(t, "n_releases", (double)rep->tare.n_releases);
		cJSON_AddItemToObject(root, "tare", t);
	}
	if (rep->has_coast) {
		cJSON *t = cJSON_CreateObject();
		cJSON_AddStringToObject(t, "file", o->coast_path);
		cli_json_num(t, "viscous_per_s", rep->coast.fit.viscous_per_s);
		cli_json_num(t, "viscous_stderr_per_s", rep->coast.fit.viscous_stderr_per_s);
		cli_json_num(t, "coulomb_rad_per_s2", rep->coast.fit.coulomb_rad_per_s2);
		cli_json_num(t, "coulomb_stderr_rad_per_s2", rep->coast.fit.coulomb_stderr_rad_per_s2);
		cli_json_num(t, "c_mech_nms_per_rad", rep->coast.c_mech_nms);
		cli_json_num(t, "friction_moment_nm", rep->coast.m_f_nm);
		cJSON_AddItemToObject(root, "coast_down", t);
	}
	return root;
}

/*
 * --store: the summary's numbers, the whole --json object and the
 * provenance into the database, and I_L, K1, K2 onto the vehicle, in one
 * transaction (analysis/store.h). *id and db_path say where it went.
 */
static int store_run(const struct opts *o, const struct damping_report *rep,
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
		return cli_fail(1, "out of memory");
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
	p.run_path = o->run_path;
	p.command = cmdline;
	p.rig = rig_name;
	if ((rc = cli_store_open(o->db, &st)) == 0) {
		if (store_add_balance_run(st, o->vehicle, &b, &p, 1, id, &err))
			rc = cli_fail_err(&err);
		ad_strlcpy(db_path, store_path(st), db_size);
		store_close(st);
	}
	free(txt);
	return rc;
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
	pv("Coulomb friction Delta = M_f/C1", v->coulomb_rad * AD_DEG_PER_RAD, v->coulomb_stderr_rad * AD_DEG_PER_RAD,
	   "deg", "%.3g");
}

static void print_text(const struct opts *o, const struct damping_report *rep)
{
	printf("%s: %zu release%s, %.6g Hz sampling\n", o->run_path, rep->n_releases,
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
		if (damping_coulomb_significant(&d->fit))
			printf("  warning: Coulomb friction Delta = %.3g +- %.2g deg is significant: the "
			       "viscous D above is inflated; the Feeny-Liang D is %.5g +- %.2g 1/s\n",
			       d->fit.coulomb_rad * AD_DEG_PER_RAD, d->fit.coulomb_stderr_rad * AD_DEG_PER_RAD,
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
		printf("  tare %s: f_n %.5g Hz, D %.5g 1/s subtracted (%zu releases)\n", o->tare_path,
		       sqrt(rep->tare.omega_n2) / (2 * AD_PI), rep->tare.damping_per_s,
		       rep->tare.n_releases);
	if (rep->has_coast)
		printf("  coast-down %s: mechanical c %.4g N m s/rad (D %.4g 1/s subtracted), "
		       "bearing friction %.4g N m\n",
		       o->coast_path, rep->coast.c_mech_nms, rep->coast.fit.viscous_per_s / 2,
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
		       1e-3 * p->step_peak_rad_per_nm * AD_DEG_PER_RAD, p->step_peak_time_s,
		       1e-3 * p->step_final_rad_per_nm * AD_DEG_PER_RAD);
		printf("  impulse of 1 mN m s: initial rate %.4g deg/s, max yaw %.4g deg at %.3g s\n",
		       1e-3 * p->impulse_rate_rad_s_per_nms * AD_DEG_PER_RAD,
		       1e-3 * p->impulse_peak_rad_per_nms * AD_DEG_PER_RAD, p->impulse_peak_time_s);
	}
	printf("\nverdict: %s\n", oscill_band_advice(rep->band));
}

static int print_json(const struct opts *o, const struct damping_report *rep)
{
	return cli_json_print(report_json(o, rep), 1);
}

/* ---- plot ----------------------------------------------------------------- */

/* The plot's three panels, written and rendered; 0 or the error (err). */
static int make_plot(const struct opts *o, const struct record *r, const struct damping_report *rep,
		     struct ad_error *err)
{
	size_t k = (size_t)(o->plot_release - 1);
	const struct damping_release *d = &rep->releases[k];
	const struct oscill_release *rel = &r->d.rel[k];
	struct plot *p = NULL;
	const char *f1, *f2, *f3;
	double *rows = NULL, *freq = NULL, *amp = NULL, *sp = NULL, pk[2] = { d->v.fft.freq_hz, 0 };
	size_t n, nb, m = 0;
	char title[512], quoted[1100];
	int rc;

	if ((rc = damping_fit_rows(&r->d, d, k, &rows, &n, err)) ||
	    (rc = spectrum_amplitude(r->s.v + rel->release, n, r->d.rate_hz, SPECTRUM_RECT, 8, &freq,
				     &amp, &nb, err)))
		goto out;
	if (!(sp = malloc((nb + 1) * 2 * sizeof(*sp)))) {
		rc = ad_error_set(err, AD_ERR_NOMEM, "out of memory");
		goto out;
	}
	for (size_t i = 0; i < nb && freq[i] <= 4 * d->v.fft.freq_hz; i++, m++) {
		sp[2 * m] = freq[i];
		sp[2 * m + 1] = amp[i] * AD_DEG_PER_RAD;
		pk[1] = fmax(pk[1], sp[2 * m + 1]);
	}
	if ((rc = plot_new(o->plot, &p, err)) || (rc = plot_data(p, rows, n, 5, &f1, err)) ||
	    (rc = plot_data(p, sp, m, 2, &f2, err)) || (rc = plot_data(p, pk, 1, 2, &f3, err)))
		goto out;
	snprintf(title, sizeof(title), "%s, release %zu: f_d %.4f Hz, D %.4f 1/s, zeta %.4f",
		 o->run_path, d->index, d->v.damped_freq_hz, d->v.damping_per_s, d->v.zeta);
	plot_cmd(p, "set multiplot layout 3,1 title %s noenhanced",
		 plot_quote(quoted, sizeof(quoted), title));
	plot_cmd(p, "set xlabel 'time after release (s)'; set ylabel 'angle (deg)'; set grid");
	plot_cmd(p, "plot '%s' using 1:2 with lines title 'angle', '%s' using 1:3 with lines title 'NLS fit', "
		    "'%s' using 1:4 with lines dt 2 title 'envelope c + A e^{-Dt}'", f1, f1, f1);
	plot_cmd(p, "set xlabel 'frequency (Hz)'; set ylabel 'amplitude (deg)'");
	plot_cmd(p, "plot '%s' using 1:2 with lines title 'spectrum (8x zero-padded)', '%s' using 1:2 "
		    "with impulses lw 2 title sprintf('FFT peak %%.4f Hz', %.8g)", f2, f3, d->v.fft.freq_hz);
	plot_cmd(p, "set xlabel 'time after release (s)'; set ylabel 'residual (deg)'");
	plot_cmd(p, "plot '%s' using 1:5 with lines title 'angle - fit'", f1);
	plot_cmd(p, "unset multiplot");
	rc = plot_render(p, err);
out:
	plot_free(p);
	free(rows);
	free(sp);
	free(freq);
	free(amp);
	return rc;
}

/* ---- main ------------------------------------------------------------------ */

/* The rig's [balance] values where no option gave them; the threshold to use. */
static double apply_rig(struct opts *o, const struct rig *rig, int have_rig)
{
	int bal = have_rig && rig->balance.present;

	if (bal) {
		if (o->an.inertia_kgm2 < 0 && rig->balance.inertia_kgm2 > 0)
			o->an.inertia_kgm2 = rig->balance.inertia_kgm2;
		if (o->an.ref_area_m2 <= 0)
			o->an.ref_area_m2 = rig->balance.ref_area_m2;
		if (o->an.ref_length_m <= 0)
			o->an.ref_length_m = rig->balance.ref_length_m;
	}
	if (o->an.inertia_kgm2 < 0)
		cli_warn("no inertia (give --inertia-kgm2 KGM2, or a rig with [balance] inertia_kgm2; "
			 "'aerodaq inertia' measures it): C1, C2, K1, K2 not computed");
	if (o->threshold_deg > 0)
		return o->threshold_deg;
	return bal && rig->balance.release_threshold_deg > 0 ? rig->balance.release_threshold_deg
							      : DAMPING_DEFAULT_THRESHOLD_DEG;
}

/* The run, its tare or coast-down and its air, analysed into rep; 0 or the exit status. */
static int analyse(struct opts *o, const struct rig *rig, int have_rig, struct record *r,
		   struct damping_report *rep)
{
	struct damping_tare tare;
	struct damping_coast coast;
	struct damping_air air;
	struct ad_table *aux = NULL;
	struct ad_error err = CLI_ERROR;
	double threshold_deg = apply_rig(o, rig, have_rig);
	int rc;

	if ((rc = record_releases(o, threshold_deg, r)) ||
	    (o->tare_path && (rc = tare_from(o, &o->an, threshold_deg, &tare))) ||
	    (o->coast_path && (rc = coast_from(o, &coast))))
		return rc;
	if (air_columns(o, rig, have_rig, r, &aux, &air, &err)) {
		table_free(aux);
		return cli_fail_err(&err);
	}
	rc = damping_analyse(&r->d, &air, &o->an, o->tare_path ? &tare : NULL,
			     o->coast_path ? &coast : NULL, rep, &err);
	table_free(aux);
	if (rc) {
		for (size_t k = 0; k < rep->n_releases; k++)
			cli_fail(2, "%s", rep->releases[k].error);
		return cli_fail_err(&err);
	}
	if (o->plot && ((size_t)o->plot_release > rep->n_releases ||
			!rep->releases[o->plot_release - 1].ok))
		return cli_usage("--plot-release %ld: no such analysed release (%zu found)",
				 o->plot_release, rep->n_releases);
	return 0;
}

/* The report, --store, --plot: 0 or the exit status. */
static int report(const struct opts *o, const struct record *r, const struct damping_report *rep,
		  const struct rig *rig, int have_rig, const char *cmdline)
{
	struct ad_error err = CLI_ERROR;
	char db_path[4096] = "";
	int64_t run_id = 0;
	int rc = 0, plot_rc;

	if (o->store && (rc = store_run(o, rep, have_rig ? rig->name : NULL, cmdline, &run_id,
					db_path, sizeof(db_path))))
		return rc;
	plot_rc = o->plot ? make_plot(o, r, rep, &err) : 0;
	if (o->json) {
		rc = print_json(o, rep);
	} else {
		print_text(o, rep);
		if (o->store)
			printf("\nstored as balance run #%lld of %s in %s (I_L, K1, K2 written to the "
			       "vehicle)\n", (long long)run_id, o->vehicle, db_path);
	}
	return cli_plot_finish(plot_rc, &err) ? CLI_PLOT_FAILED : rc;
}

int cmd_damping(int argc, char **argv)
{
	struct opts o = { 0 };
	struct cli_parsed p;
	struct rig rig;
	struct record r;
	struct damping_report rep = { 0 };
	struct ad_error err = CLI_ERROR;
	char cmdline[2048];
	int rc, have_rig = 0;

	cli_command_line(argc, argv, cmdline, sizeof(cmdline));	/* as typed, for --store */
	o.an.inertia_kgm2 = -1;		/* not given: the rig's, else none */
	o.an.airspeed_mps = -1;	/* not given: from the pitot */
	if ((rc = cli_parse(&spec_damping, argc, argv, &o, &p)))
		return rc;
	o.run_path = p.args[0];
	if (o.store != (o.vehicle != NULL))
		rc = cli_usage("--store and --vehicle NAME go together");
	else if (o.db && !o.store)
		rc = cli_usage("--db is the database of --store; give --store --vehicle NAME too");
	cli_parsed_free(&p);
	if (rc)
		return rc;
	cli_install_log(o.verbose);
	/* the record first (its rig_file), then the rig for the [balance] values */
	if (record_read(&o, o.run_path, &r, &err)) {
		record_free(&r);
		return cli_fail_err(&err);
	}
	if ((rc = load_rig_for(o.rig, r.s.table, &rig, &have_rig)) == 0 &&
	    (rc = analyse(&o, &rig, have_rig, &r, &rep)) == 0)
		rc = report(&o, &r, &rep, &rig, have_rig, cmdline);
	damping_report_free(&rep);
	record_free(&r);
	return rc;
}

AD_COMMAND(damping, "C1, C2, damping ratio and natural frequency from balance releases");
