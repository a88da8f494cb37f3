/*
 * cmd_db.c - `aerodaq db`: the motor and vehicle database from the
 * command line (docs/man/aerodaq-db.1, docs/database.md). A thin layer
 * over analysis/store.h: parse, call, print.
 */
#include <getopt.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <unistd.h>

#include <cjson/cJSON.h>

#include "analysis/curve.h"
#include "common/format/motor.h"
#include "analysis/db/store.h"
#include "analysis/cmd/cli.h"
#include "common/log.h"
#include "common/util.h"

void help_db(FILE *out);
int cmd_db(int argc, char **argv);

struct db_opts {
	const char *db;
	int json;
	const char *klass;
	const char *manufacturer;
	const char *source;
	int eng, rse;
	const char *output;
	long curve_id;
};

static struct store *open_store(const struct db_opts *o)
{
	struct ad_error err = CLI_ERROR;
	struct store *st;

	ad_error_clear(&err);
	if (store_open(o->db, &st, &err) < 0)
		cli_die_err(&err);
	return st;
}

/* ---- JSON ------------------------------------------------------------ */

static void json_num(cJSON *o, const char *key, double v)
{
	if (isfinite(v))
		cJSON_AddNumberToObject(o, key, v);
	else
		cJSON_AddNullToObject(o, key);
}

static void json_str(cJSON *o, const char *key, const char *v)
{
	if (v && *v)
		cJSON_AddStringToObject(o, key, v);
	else
		cJSON_AddNullToObject(o, key);
}

static int has_stated(const struct store_motor *m)
{
	return isfinite(m->total_impulse_ns) || isfinite(m->average_thrust_n) ||
	       isfinite(m->burn_time_s);
}

/*
 * A motor as JSON with the keys of `aerodaq thrust --json` for its
 * numbers: the stated (certified / published) values when the record has
 * them, else those computed from its first curve; "values_from" says
 * which, and "stated" and "computed" keep both apart.
 */
static cJSON *motor_json(const struct store_motor *m)
{
	cJSON *o = cJSON_CreateObject(), *st, *cp;
	int stated = has_stated(m);
	double isp = m->isp_s;

	cJSON_AddNumberToObject(o, "id", (double)m->id);
	json_str(o, "manufacturer", m->manufacturer);
	json_str(o, "manufacturer_abbrev", m->manufacturer_abbrev);
	json_str(o, "designation", m->designation);
	json_str(o, "common_name", m->common_name);
	json_str(o, "impulse_class", m->impulse_class[0] ? m->impulse_class
							 : m->curve_impulse_class);
	json_num(o, "diameter_mm", m->diameter_mm);
	json_num(o, "length_mm", m->length_mm);
	json_str(o, "delays", m->delays);
	json_num(o, "prop_mass_kg", m->prop_mass_kg);
	json_num(o, "total_mass_kg", m->total_mass_kg);
	json_str(o, "type", m->type);
	json_str(o, "source", m->source);
	json_str(o, "cert_org", m->cert_org);
	if (stated) {
		json_num(o, "total_impulse_ns", m->total_impulse_ns);
		json_num(o, "burn_time_s", m->burn_time_s);
		json_num(o, "average_thrust_n", m->average_thrust_n);
		json_num(o, "peak_thrust_n", m->peak_thrust_n);
	} else {
		json_num(o, "total_impulse_ns", m->curve_total_impulse_ns);
		json_num(o, "burn_time_s", m->curve_burn_time_s);
		json_num(o, "average_thrust_n", m->curve_average_thrust_n);
		json_num(o, "peak_thrust_n", m->curve_peak_thrust_n);
	}
	/* Isp = I / (m_prop g0) (reference/static-test.md) when not stated. */
	if (!isfinite(isp) && isfinite(m->prop_mass_kg) && m->prop_mass_kg > 0)
		isp = (stated ? m->total_impulse_ns : m->curve_total_impulse_ns) /
		      (m->prop_mass_kg * AD_G0);
	json_num(o, "isp_s", isp);
	cJSON_AddStringToObject(o, "values_from", stated ? "stated" : m->curve_id ? "curve" : "none");
	st = cJSON_AddObjectToObject(o, "stated");
	json_num(st, "total_impulse_ns", m->total_impulse_ns);
	json_num(st, "burn_time_s", m->burn_time_s);
	json_num(st, "average_thrust_n", m->average_thrust_n);
	json_num(st, "peak_thrust_n", m->peak_thrust_n);
	json_num(st, "isp_s", m->isp_s);
	cp = cJSON_AddObjectToObject(o, "computed");
	if (m->curve_id)
		cJSON_AddNumberToObject(cp, "curve_id", (double)m->curve_id);
	else
		cJSON_AddNullToObject(cp, "curve_id");
	json_num(cp, "total_impulse_ns", m->curve_total_impulse_ns);
	json_num(cp, "burn_time_s", m->curve_burn_time_s);
	json_num(cp, "average_thrust_n", m->curve_average_thrust_n);
	json_num(cp, "peak_thrust_n", m->curve_peak_thrust_n);
	json_str(cp, "impulse_class", m->curve_impulse_class);
	cJSON_AddNumberToObject(o, "curves", (double)m->n_curves);
	return o;
}

static cJSON *curve_json(const struct store_curve *c)
{
	cJSON *o = cJSON_CreateObject();

	cJSON_AddNumberToObject(o, "id", (double)c->id);
	json_str(o, "source", c->source);
	json_str(o, "format", c->format);
	json_str(o, "file", c->file_path);
	json_str(o, "file_sha256", c->file_sha256);
	cJSON_AddNumberToObject(o, "points", (double)c->n_points);
	json_num(o, "total_impulse_ns", c->total_impulse_ns);
	json_num(o, "window_impulse_ns", c->window_impulse_ns);
	json_num(o, "burn_time_s", c->burn_time_s);
	json_num(o, "average_thrust_n", c->average_thrust_n);
	json_num(o, "peak_thrust_n", c->peak_thrust_n);
	json_str(o, "impulse_class", c->impulse_class);
	json_str(o, "created_utc", c->created_utc);
	return o;
}

static cJSON *vehicle_json(const struct store_vehicle *v)
{
	cJSON *o = cJSON_CreateObject();

	cJSON_AddNumberToObject(o, "id", (double)v->id);
	json_str(o, "name", v->name);
	json_str(o, "owner", v->owner);
	json_num(o, "diameter_m", v->diameter_m);
	json_num(o, "length_m", v->length_m);
	json_num(o, "empty_mass_kg", v->empty_mass_kg);
	json_num(o, "cg_m", v->cg_m);
	json_num(o, "cp_m", v->cp_m);
	json_num(o, "cd", v->cd);
	json_str(o, "cd_source", v->cd_source);
	json_num(o, "inertia_kgm2", v->inertia_kgm2);
	json_num(o, "k1_m3", v->k1_m3);
	json_num(o, "k2_m4", v->k2_m4);
	json_str(o, "stability_source", v->stability_source);
	json_num(o, "nozzle_cg_m", v->nozzle_cg_m);
	json_num(o, "ref_area_m2", v->ref_area_m2);
	json_num(o, "ref_length_m", v->ref_length_m);
	json_num(o, "mount_diameter_m", v->mount_diameter_m);
	json_num(o, "mount_length_m", v->mount_length_m);
	json_num(o, "guide_length_m", v->guide_length_m);
	json_str(o, "note", v->note);
	json_str(o, "created_utc", v->created_utc);
	json_str(o, "updated_utc", v->updated_utc);
	return o;
}

static cJSON *flight_json(const struct store_flight *f)
{
	cJSON *o = cJSON_CreateObject();

	cJSON_AddNumberToObject(o, "id", (double)f->id);
	json_str(o, "vehicle", f->vehicle_name);
	cJSON_AddNumberToObject(o, "vehicle_id", (double)f->vehicle_id);
	json_str(o, "motor", f->motor_name);
	if (f->motor_id)
		cJSON_AddNumberToObject(o, "motor_id", (double)f->motor_id);
	else
		cJSON_AddNullToObject(o, "motor_id");
	json_str(o, "date", f->date);
	json_str(o, "site", f->site);
	json_num(o, "site_altitude_m", f->site_altitude_m);
	json_num(o, "site_temperature_c", f->site_temperature_c);
	json_num(o, "delay_s", f->delay_s);
	json_num(o, "liftoff_mass_kg", f->liftoff_mass_kg);
	json_num(o, "diameter_m", f->diameter_m);
	json_num(o, "length_m", f->length_m);
	json_num(o, "apogee_m", f->apogee_m);
	json_num(o, "apogee_error_pct", f->apogee_error_pct);
	json_str(o, "apogee_method", f->apogee_method);
	json_str(o, "source", f->source);
	json_str(o, "note", f->note);
	return o;
}

static cJSON *test_json(const struct store_static_test *t)
{
	cJSON *o = cJSON_CreateObject();

	cJSON_AddNumberToObject(o, "id", (double)t->id);
	json_str(o, "motor", t->motor_name);
	cJSON_AddNumberToObject(o, "motor_id", (double)t->motor_id);
	cJSON_AddNumberToObject(o, "curve_id", (double)t->curve_id);
	json_str(o, "rig", t->rig);
	json_str(o, "run_file", t->run_path);
	json_str(o, "run_sha256", t->run_sha256);
	json_str(o, "command", t->command);
	json_str(o, "options", t->options);
	json_str(o, "created_utc", t->created_utc);
	json_num(o, "samples", t->samples);
	json_num(o, "rate_hz", t->rate_hz);
	json_num(o, "tare_n", t->tare_n);
	json_num(o, "drift_n_per_s", t->drift_n_per_s);
	json_num(o, "total_impulse_ns", t->total_impulse_ns);
	json_num(o, "window_impulse_ns", t->window_impulse_ns);
	json_num(o, "ignition_time_s", t->ignition_time_s);
	json_num(o, "burnout_time_s", t->burnout_time_s);
	json_num(o, "burn_time_s", t->burn_time_s);
	json_num(o, "average_thrust_n", t->average_thrust_n);
	json_num(o, "peak_thrust_n", t->peak_thrust_n);
	json_num(o, "peak_time_s", t->peak_time_s);
	json_str(o, "impulse_class", t->impulse_class);
	json_num(o, "percent_of_class", t->percent_of_class);
	json_str(o, "designation", t->designation);
	json_num(o, "isp_s", t->isp_s);
	json_num(o, "impulse_uncertainty_ns", t->impulse_uncertainty_ns);
	json_num(o, "stand_frequency_hz", t->stand_frequency_hz);
	json_num(o, "noise_rms_n", t->noise_rms_n);
	return o;
}

static cJSON *balance_json(const struct store_balance_run *b)
{
	cJSON *o = cJSON_CreateObject();

	cJSON_AddNumberToObject(o, "id", (double)b->id);
	cJSON_AddNumberToObject(o, "vehicle_id", (double)b->vehicle_id);
	json_num(o, "airspeed_mps", b->airspeed_mps);
	json_num(o, "rho_kg_m3", b->rho_kg_m3);
	json_num(o, "damped_frequency_hz", b->damped_frequency_hz);
	json_num(o, "natural_frequency_hz", b->natural_frequency_hz);
	json_num(o, "damping_rate_per_s", b->damping_rate_per_s);
	json_num(o, "damping_ratio", b->damping_ratio);
	json_num(o, "damping_ratio_stderr", b->damping_ratio_stderr);
	json_num(o, "c1_nm_per_rad", b->c1_nm_per_rad);
	json_num(o, "c2_nms_per_rad", b->c2_nms_per_rad);
	json_num(o, "inertia_kgm2", b->inertia_kgm2);
	json_num(o, "k1_m3", b->k1_m3);
	json_num(o, "k2_m4", b->k2_m4);
	json_num(o, "coulomb_friction_rad", b->coulomb_friction_rad);
	json_num(o, "releases", b->releases);
	json_str(o, "run_file", b->run_path);
	json_str(o, "run_sha256", b->run_sha256);
	json_str(o, "command", b->command);
	json_str(o, "created_utc", b->created_utc);
	return o;
}

static void print_json(cJSON *o)
{
	char *s = cJSON_Print(o);

	if (!s)
		cli_die(1, "out of memory");
	fputs(s, stdout);
	fputc('\n', stdout);
	free(s);
	cJSON_Delete(o);
}

/* ---- text output ----------------------------------------------------- */

/* "%.*f" or "-" for an unknown number, into a rotating buffer. */
static const char *num(double v, int decimals)
{
	static char bufs[8][32];
	static int i;
	char *b = bufs[i++ % 8];

	if (!isfinite(v))
		return "-";
	snprintf(b, 32, "%.*f", decimals, v);
	return b;
}

static void print_motor_line(const struct store_motor *m)
{
	int stated = has_stated(m);

	printf("%5lld  %-4s %-22.22s %-16.16s %-8.8s %5s %6s %8s %9s %7s %2zu  %s\n",
	       (long long)m->id, m->impulse_class[0] ? m->impulse_class : m->curve_impulse_class,
	       m->manufacturer, m->designation, m->common_name, num(m->diameter_mm, 0),
	       num(m->length_mm, 0),
	       num(stated ? m->average_thrust_n : m->curve_average_thrust_n, 1),
	       num(stated ? m->total_impulse_ns : m->curve_total_impulse_ns, 1),
	       num(stated ? m->burn_time_s : m->curve_burn_time_s, 2), m->n_curves, m->source);
}

static void print_motor(struct store *st, const struct store_motor *m, int json)
{
	struct store_curve *c = NULL;
	struct ad_error err = CLI_ERROR;
	size_t n = 0;

	ad_error_clear(&err);
	if (store_motor_curves(st, m->id, &c, &n, &err) < 0)
		cli_die_err(&err);
	if (json) {
		cJSON *o = motor_json(m), *arr = cJSON_AddArrayToObject(o, "curve_list");
		for (size_t i = 0; i < n; i++)
			cJSON_AddItemToArray(arr, curve_json(&c[i]));
		json_str(o, "note", m->note);
		json_str(o, "case_info", m->case_info);
		json_str(o, "prop_info", m->prop_info);
		json_str(o, "thrustcurve_motor_id", m->tc_motor_id);
		json_str(o, "created_utc", m->created_utc);
		print_json(o);
		free(c);
		return;
	}
	printf("motor #%lld: %s %s", (long long)m->id, m->manufacturer, m->designation);
	if (m->common_name[0])
		printf(" (%s)", m->common_name);
	printf("\n  class %s, %s mm x %s mm, delays %s, propellant %s kg, total %s kg\n",
	       m->impulse_class[0] ? m->impulse_class : m->curve_impulse_class,
	       num(m->diameter_mm, 0), num(m->length_mm, 0), m->delays[0] ? m->delays : "-",
	       num(m->prop_mass_kg, 4), num(m->total_mass_kg, 4));
	printf("  type %s, source %s%s%s\n", m->type[0] ? m->type : "-", m->source,
	       m->cert_org[0] ? ", certified by " : "", m->cert_org);
	printf("  stated:   total impulse %s N s, average thrust %s N, peak %s N, burn time %s s, Isp %s s\n",
	       num(m->total_impulse_ns, 1), num(m->average_thrust_n, 2), num(m->peak_thrust_n, 1),
	       num(m->burn_time_s, 2), num(m->isp_s, 1));
	for (size_t i = 0; i < n; i++)
		printf("  curve #%lld (%s, %s, %zu points): total impulse %s N s, average thrust %s N, "
		       "peak %s N, burn time %s s, class %s\n    from %s\n",
		       (long long)c[i].id, c[i].source, c[i].format, c[i].n_points,
		       num(c[i].total_impulse_ns, 1), num(c[i].average_thrust_n, 2),
		       num(c[i].peak_thrust_n, 1), num(c[i].burn_time_s, 2), c[i].impulse_class,
		       c[i].file_path[0] ? c[i].file_path : "-");
	if (m->note[0])
		printf("  note: %s\n", m->note);
	free(c);
}

static void print_vehicle(struct store *st, const struct store_vehicle *v, int json)
{
	struct store_flight *fl = NULL;
	struct store_balance_run *br = NULL;
	size_t nf = 0, nb = 0;
	struct ad_error err = CLI_ERROR;

	ad_error_clear(&err);
	if (store_list_flights(st, v->id, &fl, &nf, &err) < 0 ||
	    store_list_balance_runs(st, v->id, &br, &nb, &err) < 0)
		cli_die_err(&err);
	if (json) {
		cJSON *o = vehicle_json(v), *a = cJSON_AddArrayToObject(o, "flights"), *b;
		for (size_t i = 0; i < nf; i++)
			cJSON_AddItemToArray(a, flight_json(&fl[i]));
		b = cJSON_AddArrayToObject(o, "balance_runs");
		for (size_t i = 0; i < nb; i++)
			cJSON_AddItemToArray(b, balance_json(&br[i]));
		print_json(o);
	} else {
		printf("vehicle #%lld: %s", (long long)v->id, v->name);
		if (v->owner[0])
			printf(" (%s)", v->owner);
		printf("\n");
		printf("  diameter %s m, length %s m, empty mass %s kg, CG %s m, CP %s m\n",
		       num(v->diameter_m, 4), num(v->length_m, 3), num(v->empty_mass_kg, 3),
		       num(v->cg_m, 3), num(v->cp_m, 3));
		printf("  Cd %s (%s)\n", num(v->cd, 4), v->cd_source[0] ? v->cd_source : "no source");
		printf("  I_L %s kg m^2, K1 %s m^3, K2 %s m^4 (%s), nozzle %s m aft of CG\n",
		       num(v->inertia_kgm2, 6), num(v->k1_m3, 6), num(v->k2_m4, 6),
		       v->stability_source[0] ? v->stability_source : "no source",
		       num(v->nozzle_cg_m, 3));
		printf("  launch guide %s m\n", num(v->guide_length_m, 2));
		if (v->note[0])
			printf("  note: %s\n", v->note);
		for (size_t i = 0; i < nf; i++)
			printf("  flight #%lld %s: %s%s, apogee %s m +- %s %% (%s), site %s m, %s C\n",
			       (long long)fl[i].id, fl[i].date[0] ? fl[i].date : "-", fl[i].motor_name,
			       fl[i].motor_id ? "" : " (not linked)", num(fl[i].apogee_m, 1),
			       num(fl[i].apogee_error_pct, 1),
			       fl[i].apogee_method[0] ? fl[i].apogee_method : "-",
			       num(fl[i].site_altitude_m, 0), num(fl[i].site_temperature_c, 1));
		for (size_t i = 0; i < nb; i++)
			printf("  balance run #%lld: %s m/s, zeta %s, fn %s Hz, K1 %s, K2 %s\n",
			       (long long)br[i].id, num(br[i].airspeed_mps, 1),
			       num(br[i].damping_ratio, 4), num(br[i].natural_frequency_hz, 3),
			       num(br[i].k1_m3, 6), num(br[i].k2_m4, 6));
	}
	free(fl);
	free(br);
}

/* ---- subcommands ----------------------------------------------------- */

static int do_import(struct db_opts *o, int argc, char **argv)
{
	struct store *st;
	struct ad_error err = CLI_ERROR;
	cJSON *arr = o->json ? cJSON_CreateArray() : NULL;
	int rc = 0;

	if (argc < 1)
		cli_usage_error("db import: expected FILE...");
	st = open_store(o);
	ad_error_clear(&err);
	if (o->source && store_set_import_source(st, o->source, &err) < 0)
		cli_die_err(&err);
	for (int i = 0; i < argc; i++) {
		struct store_import_result r;
		ad_error_clear(&err);
		rc = store_import(st, argv[i], &r, &err);
		if (rc < 0) {
			store_close(st);
			cJSON_Delete(arr);
			cli_die_err(&err);
		}
		if (arr) {
			cJSON *j = cJSON_CreateObject();
			cJSON_AddStringToObject(j, "file", argv[i]);
			cJSON_AddStringToObject(j, "kind", r.kind);
			cJSON_AddBoolToObject(j, "already_imported", r.already_imported);
			cJSON_AddNumberToObject(j, "motors_added", (double)r.motors_added);
			cJSON_AddNumberToObject(j, "motors_existing", (double)r.motors_skipped);
			cJSON_AddNumberToObject(j, "curves_added", (double)r.curves_added);
			cJSON_AddNumberToObject(j, "curves_existing", (double)r.curves_skipped);
			cJSON_AddNumberToObject(j, "vehicles_added", (double)r.vehicles_added);
			cJSON_AddNumberToObject(j, "flights_added", (double)r.flights_added);
			cJSON_AddNumberToObject(j, "flights_linked", (double)r.flights_linked);
			cJSON_AddItemToArray(arr, j);
		} else if (r.already_imported) {
			printf("%s: already imported (same SHA-256), nothing added\n", argv[i]);
		} else {
			printf("%s (%s): %zu motors added, %zu already stored; %zu curves added, "
			       "%zu already stored; %zu vehicles, %zu flights added; %zu flights linked "
			       "to motors\n",
			       argv[i], r.kind, r.motors_added, r.motors_skipped, r.curves_added,
			       r.curves_skipped, r.vehicles_added, r.flights_added, r.flights_linked);
		}
	}
	if (arr)
		print_json(arr);
	store_close(st);
	return 0;
}

/*
 * A JSON array printed an element at a time into one reused buffer, so a
 * listing of 10 000 motors never holds one tree of all of them (nor its
 * 8 MB text) in memory.
 */
struct json_stream {
	size_t n;
	char buf[16384];
};

static struct json_stream *json_stream_begin(struct json_stream *js)
{
	js->n = 0;
	fputc('[', stdout);
	return js;
}

/* Prints o as the next element and frees it. */
static void json_stream_item(struct json_stream *js, cJSON *o)
{
	if (!o)
		cli_die(1, "out of memory");
	fputs(js->n++ ? ",\n" : "\n", stdout);
	if (cJSON_PrintPreallocated(o, js->buf, (int)sizeof(js->buf), 1)) {
		fputs(js->buf, stdout);
	} else {
		char *t = cJSON_Print(o);	/* larger than the buffer */
		if (!t)
			cli_die(1, "out of memory");
		fputs(t, stdout);
		free(t);
	}
	cJSON_Delete(o);
}

static void json_stream_end(struct json_stream *js)
{
	fputs(js->n ? "\n]\n" : "]\n", stdout);
}

static int do_list(struct db_opts *o, int argc, char **argv)
{
	struct ad_error err = CLI_ERROR;
	struct store *st;
	struct json_stream js = { 0 }, *arr = NULL;
	const char *what;

	if (argc != 1)
		cli_usage_error("db list: expected motors, vehicles, flights, tests or balance");
	what = argv[0];
	st = open_store(o);
	ad_error_clear(&err);
	if (o->json)
		arr = json_stream_begin(&js);
	if (strcmp(what, "motors") == 0) {
		struct store_motor_filter f = { o->klass, o->manufacturer, o->source, 0 };
		struct store_motor *m;
		size_t n;
		if (store_list_motors(st, &f, &m, &n, &err) < 0)
			cli_die_err(&err);
		if (!arr)
			printf("%5s  %-4s %-22s %-16s %-8s %5s %6s %8s %9s %7s %2s  %s\n", "id",
			       "cls", "manufacturer", "designation", "common", "d_mm", "l_mm",
			       "F_avg_N", "I_tot_Ns", "t_b_s", "c", "source");
		for (size_t i = 0; i < n; i++) {
			if (arr)
				json_stream_item(arr, motor_json(&m[i]));
			else
				print_motor_line(&m[i]);
		}
		free(m);
	} else if (strcmp(what, "vehicles") == 0) {
		struct store_vehicle *v;
		size_t n;
		if (store_list_vehicles(st, &v, &n, &err) < 0)
			cli_die_err(&err);
		if (!arr)
			printf("%4s  %-26s %8s %7s %9s %6s %9s\n", "id", "name", "diam_m", "len_m",
			       "empty_kg", "cd", "I_L");
		for (size_t i = 0; i < n; i++) {
			if (arr)
				json_stream_item(arr, vehicle_json(&v[i]));
			else
				printf("%4lld  %-26.26s %8s %7s %9s %6s %9s\n", (long long)v[i].id,
				       v[i].name, num(v[i].diameter_m, 4), num(v[i].length_m, 3),
				       num(v[i].empty_mass_kg, 3), num(v[i].cd, 3),
				       num(v[i].inertia_kgm2, 5));
		}
		free(v);
	} else if (strcmp(what, "flights") == 0) {
		struct store_flight *fl;
		size_t n;
		if (store_list_flights(st, 0, &fl, &n, &err) < 0)
			cli_die_err(&err);
		if (!arr)
			printf("%4s  %-10s %-24s %-16s %6s %9s %6s  %s\n", "id", "date", "vehicle",
			       "motor", "linked", "apogee_m", "err_%", "method");
		for (size_t i = 0; i < n; i++) {
			if (arr)
				json_stream_item(arr, flight_json(&fl[i]));
			else
				printf("%4lld  %-10.10s %-24.24s %-16.16s %6s %9s %6s  %s\n",
				       (long long)fl[i].id, fl[i].date, fl[i].vehicle_name,
				       fl[i].motor_name, fl[i].motor_id ? "yes" : "no",
				       num(fl[i].apogee_m, 1), num(fl[i].apogee_error_pct, 1),
				       fl[i].apogee_method);
		}
		free(fl);
	} else if (strcmp(what, "tests") == 0) {
		struct store_static_test *t;
		size_t n;
		if (store_list_static_tests(st, &t, &n, &err) < 0)
			cli_die_err(&err);
		if (!arr)
			printf("%4s  %-24s %-10s %9s %8s %7s %-4s  %s\n", "id", "motor", "design.",
			       "I_tot_Ns", "F_avg_N", "t_b_s", "cls", "run file");
		for (size_t i = 0; i < n; i++) {
			if (arr)
				json_stream_item(arr, test_json(&t[i]));
			else
				printf("%4lld  %-24.24s %-10.10s %9s %8s %7s %-4s  %s\n",
				       (long long)t[i].id, t[i].motor_name, t[i].designation,
				       num(t[i].total_impulse_ns, 1), num(t[i].average_thrust_n, 2),
				       num(t[i].burn_time_s, 3), t[i].impulse_class, t[i].run_path);
		}
		free(t);
	} else if (strcmp(what, "balance") == 0) {
		struct store_balance_run *b;
		size_t n;
		if (store_list_balance_runs(st, 0, &b, &n, &err) < 0)
			cli_die_err(&err);
		if (!arr)
			printf("%4s %4s %8s %8s %8s %10s %10s\n", "id", "veh", "V_mps", "zeta", "fn_Hz",
			       "K1_m3", "K2_m4");
		for (size_t i = 0; i < n; i++) {
			if (arr)
				json_stream_item(arr, balance_json(&b[i]));
			else
				printf("%4lld %4lld %8s %8s %8s %10s %10s\n", (long long)b[i].id,
				       (long long)b[i].vehicle_id, num(b[i].airspeed_mps, 2),
				       num(b[i].damping_ratio, 4), num(b[i].natural_frequency_hz, 3),
				       num(b[i].k1_m3, 6), num(b[i].k2_m4, 6));
		}
		free(b);
	} else {
		cli_usage_error("db list: expected motors, vehicles, flights, tests or balance, got '%s'",
				what);
	}
	if (arr)
		json_stream_end(arr);
	store_close(st);
	return 0;
}

static int do_show(struct db_opts *o, int argc, char **argv)
{
	struct store_motor m;
	struct store_vehicle v;
	struct ad_error err = CLI_ERROR, err2 = CLI_ERROR;
	struct store *st;
	const char *kind = NULL, *name;
	int rc;

	if (argc == 2 && (strcmp(argv[0], "motor") == 0 || strcmp(argv[0], "vehicle") == 0)) {
		kind = argv[0];
		name = argv[1];
	} else if (argc == 1) {
		name = argv[0];
	} else {
		cli_usage_error("db show: expected [motor|vehicle] NAME");
	}
	st = open_store(o);
	ad_error_clear(&err);
	ad_error_clear(&err2);
	if (!kind || strcmp(kind, "motor") == 0) {
		rc = store_find_motor(st, name, &m, &err);
		if (rc == 0) {
			print_motor(st, &m, o->json);
			store_close(st);
			return 0;
		}
		if (rc != AD_ERR_NOTFOUND || kind)
			cli_die_err(&err);
	}
	rc = store_find_vehicle(st, name, &v, &err2);
	if (rc == 0) {
		print_vehicle(st, &v, o->json);
		store_close(st);
		return 0;
	}
	if (rc != AD_ERR_NOTFOUND || kind)
		cli_die_err(&err2);
	cli_die(2, "no motor or vehicle '%s' in %s (try: aerodaq db list motors)", name,
		store_path(st));
}

/*
 * KEY=VALUE, --KEY=VALUE or --KEY VALUE arguments (dashes in KEY read
 * as underscores) applied to a record through the store's field table.
 */
static void apply_settings(enum store_record_kind kind, void *rec, int argc, char **argv)
{
	for (int i = 0; i < argc; i++) {
		char key[64], *eq;
		const char *value;
		struct ad_error err = CLI_ERROR;
		const char *a = argv[i];
		int opt = strncmp(a, "--", 2) == 0;
		if (opt)
			a += 2;
		ad_strlcpy(key, a, sizeof key);
		eq = strchr(key, '=');
		if (eq) {
			*eq = '\0';
			value = strchr(a, '=') + 1;
		} else if (opt && i + 1 < argc) {
			value = argv[++i];
		} else {
			cli_usage_error("expected KEY=VALUE, got '%s' (see aerodaq db keys)", argv[i]);
		}
		for (char *p = key; *p; p++)
			if (*p == '-')
				*p = '_';
		ad_error_clear(&err);
		if (store_record_set(kind, rec, key, value, NULL, &err) < 0)
			cli_die(2, "%s", err.msg);
	}
}

static int do_add_vehicle(struct db_opts *o, int argc, char **argv)
{
	struct store_vehicle v;
	struct ad_error err = CLI_ERROR;
	struct store *st;
	int64_t id;

	if (argc < 1)
		cli_usage_error("db add-vehicle: expected NAME [KEY=VALUE...]");
	store_vehicle_init(&v);
	if (ad_strlcpy(v.name, argv[0], sizeof v.name) >= sizeof v.name)
		cli_usage_error("vehicle name longer than %zu characters", sizeof v.name - 1);
	apply_settings(STORE_REC_VEHICLE, &v, argc - 1, argv + 1);
	st = open_store(o);
	ad_error_clear(&err);
	if (store_add_vehicle(st, &v, &id, &err) < 0)
		cli_die_err(&err);
	printf("vehicle #%lld '%s' added to %s\n", (long long)id, v.name, store_path(st));
	store_close(st);
	return 0;
}

static int do_add_motor(struct db_opts *o, int argc, char **argv)
{
	struct store_motor m;
	struct ad_error err = CLI_ERROR;
	struct store *st;
	int64_t id;

	if (argc < 2)
		cli_usage_error("db add-motor: expected MANUFACTURER DESIGNATION [KEY=VALUE...]");
	store_motor_init(&m);
	ad_strlcpy(m.manufacturer, argv[0], sizeof m.manufacturer);
	ad_strlcpy(m.designation, argv[1], sizeof m.designation);
	ad_strlcpy(m.source, "user", sizeof m.source);
	apply_settings(STORE_REC_MOTOR, &m, argc - 2, argv + 2);
	st = open_store(o);
	ad_error_clear(&err);
	if (store_add_motor(st, &m, &id, &err) < 0)
		cli_die_err(&err);
	printf("motor #%lld '%s %s' added to %s\n", (long long)id, m.manufacturer, m.designation,
	       store_path(st));
	store_close(st);
	return 0;
}

static int do_add_flight(struct db_opts *o, int argc, char **argv)
{
	struct store_flight f;
	struct store_vehicle v;
	struct ad_error err = CLI_ERROR;
	struct store *st;
	int64_t id;

	if (argc < 2)
		cli_usage_error("db add-flight: expected VEHICLE MOTOR [KEY=VALUE...]");
	store_flight_init(&f);
	ad_strlcpy(f.motor_name, argv[1], sizeof f.motor_name);
	apply_settings(STORE_REC_FLIGHT, &f, argc - 2, argv + 2);
	st = open_store(o);
	ad_error_clear(&err);
	if (store_find_vehicle(st, argv[0], &v, &err) < 0)
		cli_die_err(&err);
	f.vehicle_id = v.id;
	if (store_add_flight(st, &f, &id, &err) < 0)
		cli_die_err(&err);
	printf("flight #%lld of '%s' added to %s\n", (long long)id, v.name, store_path(st));
	store_close(st);
	return 0;
}

static long parse_id(const char *what, const char *s)
{
	long id;

	if (s[0] == '#')
		s++;
	if (ad_parse_long(s, &id) < 0 || id <= 0)
		cli_usage_error("%s: expected an id (a number or #N), got '%s'", what, s);
	return id;
}

static int do_edit(struct db_opts *o, int argc, char **argv)
{
	struct ad_error err = CLI_ERROR;
	struct store *st;
	int rc;

	if (argc < 3)
		cli_usage_error("db edit: expected vehicle|motor|flight NAME|ID KEY=VALUE...");
	st = open_store(o);
	ad_error_clear(&err);
	if (strcmp(argv[0], "vehicle") == 0) {
		struct store_vehicle v;
		if (store_find_vehicle(st, argv[1], &v, &err) < 0)
			cli_die_err(&err);
		apply_settings(STORE_REC_VEHICLE, &v, argc - 2, argv + 2);
		rc = store_update_vehicle(st, &v, &err);
	} else if (strcmp(argv[0], "motor") == 0) {
		struct store_motor m;
		if (store_find_motor(st, argv[1], &m, &err) < 0)
			cli_die_err(&err);
		apply_settings(STORE_REC_MOTOR, &m, argc - 2, argv + 2);
		rc = store_update_motor(st, &m, &err);
	} else if (strcmp(argv[0], "flight") == 0) {
		struct store_flight *fl, f;
		size_t n;
		long id = parse_id("db edit flight", argv[1]);
		int found = 0;
		if (store_list_flights(st, 0, &fl, &n, &err) < 0)
			cli_die_err(&err);
		for (size_t i = 0; i < n; i++)
			if (fl[i].id == id) {
				f = fl[i];
				found = 1;
			}
		free(fl);
		if (!found)
			cli_die(2, "no flight #%ld", id);
		{
			char before[64];
			ad_strlcpy(before, f.motor_name, sizeof before);
			apply_settings(STORE_REC_FLIGHT, &f, argc - 2, argv + 2);
			if (strcmp(before, f.motor_name) != 0)
				f.motor_id = 0;	/* a new motor name is resolved again */
		}
		rc = store_update_flight(st, &f, &err);
	} else {
		cli_usage_error("db edit: expected vehicle, motor or flight, got '%s'", argv[0]);
	}
	if (rc < 0)
		cli_die_err(&err);
	printf("%s %s updated\n", argv[0], argv[1]);
	store_close(st);
	return 0;
}

static int do_remove(struct db_opts *o, int argc, char **argv)
{
	struct ad_error err = CLI_ERROR;
	struct store *st;
	int rc;

	if (argc != 2)
		cli_usage_error("db remove: expected motor|vehicle|flight|test|balance NAME|ID");
	st = open_store(o);
	ad_error_clear(&err);
	if (strcmp(argv[0], "motor") == 0) {
		struct store_motor m;
		if (store_find_motor(st, argv[1], &m, &err) < 0)
			cli_die_err(&err);
		rc = store_remove_motor(st, m.id, &err);
	} else if (strcmp(argv[0], "vehicle") == 0) {
		struct store_vehicle v;
		if (store_find_vehicle(st, argv[1], &v, &err) < 0)
			cli_die_err(&err);
		rc = store_remove_vehicle(st, v.id, &err);
	} else if (strcmp(argv[0], "flight") == 0) {
		rc = store_remove_flight(st, parse_id("db remove flight", argv[1]), &err);
	} else if (strcmp(argv[0], "test") == 0) {
		rc = store_remove_static_test(st, parse_id("db remove test", argv[1]), &err);
	} else if (strcmp(argv[0], "balance") == 0) {
		rc = store_remove_balance_run(st, parse_id("db remove balance", argv[1]), &err);
	} else {
		cli_usage_error("db remove: expected motor, vehicle, flight, test or balance, got '%s'",
				argv[0]);
	}
	if (rc < 0)
		cli_die_err(&err);
	printf("%s %s removed\n", argv[0], argv[1]);
	store_close(st);
	return 0;
}

/* Writes through motor_write_eng/rse into a temporary file, then to stdout. */
static int copy_to_stdout(const char *path)
{
	char buf[8192];
	size_t got;
	FILE *f = fopen(path, "rb");

	if (!f)
		return -1;
	while ((got = fread(buf, 1, sizeof buf, f)) > 0)
		fwrite(buf, 1, got, stdout);
	fclose(f);
	return 0;
}

static int do_export(struct db_opts *o, int argc, char **argv)
{
	struct store_motor m;
	struct motor_curve c;
	struct ad_error err = CLI_ERROR;
	struct store *st;
	char tmpdir[] = "/tmp/aerodaq-export-XXXXXX", tmp[64];
	const char *path = o->output;
	int rc;

	if (argc != 1)
		cli_usage_error("db export: expected MOTOR");
	if (o->eng + o->rse != 1)
		cli_usage_error("db export: give exactly one of --eng or --rse");
	st = open_store(o);
	ad_error_clear(&err);
	if (store_find_motor(st, argv[0], &m, &err) < 0)
		cli_die_err(&err);
	if (store_load_curve(st, m.id, o->curve_id, &c, &err) < 0)
		cli_die_err(&err);
	if (!path || strcmp(path, "-") == 0) {
		/* a fresh directory: the writers create their file, they replace none */
		if (!mkdtemp(tmpdir))
			cli_die(1, "cannot create a temporary directory");
		snprintf(tmp, sizeof tmp, "%s/export", tmpdir);
		path = tmp;
	}
	rc = o->eng ? motor_write_eng(path, &c, &err) : curve_write_rse(path, &c, &err);
	motor_curve_free(&c);
	if (rc == 0 && path == tmp)
		copy_to_stdout(tmp);
	if (path == tmp) {
		unlink(tmp);
		rmdir(tmpdir);
	}
	if (rc < 0) {
		/* name the motor, and stdout rather than the temporary file */
		char *at = strstr(err.msg, tmp);
		if (at) {
			char rest[sizeof err.msg];
			ad_strlcpy(rest, at + strlen(tmp), sizeof rest);
			snprintf(at, sizeof err.msg - (size_t)(at - err.msg), "stdout%s", rest);
		}
		ad_error_prefix(&err, "%s %s", m.manufacturer, m.designation);
		cli_die_err(&err);
	}
	if (path != tmp)
		fprintf(stderr, "aerodaq db: %s %s written to %s\n", m.manufacturer, m.designation,
			path);
	store_close(st);
	return 0;
}

static int do_keys(int argc, char **argv)
{
	static const struct {
		const char *name;
		enum store_record_kind kind;
	} kinds[] = { { "vehicle", STORE_REC_VEHICLE }, { "motor", STORE_REC_MOTOR },
		      { "flight", STORE_REC_FLIGHT } };

	for (size_t k = 0; k < AD_ARRAY_SIZE(kinds); k++) {
		const char *key, *help;
		if (argc > 0 && strcmp(argv[0], kinds[k].name) != 0)
			continue;
		printf("[%s]\n", kinds[k].name);
		for (size_t i = 0; (key = store_record_key(kinds[k].kind, i, &help)); i++)
			printf("  %-20s %s\n", key, help);
	}
	return 0;
}

static int do_summary(struct db_opts *o)
{
	struct store_counts c;
	struct ad_error err = CLI_ERROR;
	struct store *st = open_store(o);

	ad_error_clear(&err);
	if (store_count(st, &c, &err) < 0)
		cli_die_err(&err);
	if (o->json) {
		cJSON *j = cJSON_CreateObject();
		cJSON_AddStringToObject(j, "database", store_path(st));
		cJSON_AddNumberToObject(j, "schema_version", STORE_SCHEMA_VERSION);
		cJSON_AddNumberToObject(j, "motors", (double)c.motors);
		cJSON_AddNumberToObject(j, "curves", (double)c.curves);
		cJSON_AddNumberToObject(j, "points", (double)c.points);
		cJSON_AddNumberToObject(j, "static_tests", (double)c.static_tests);
		cJSON_AddNumberToObject(j, "vehicles", (double)c.vehicles);
		cJSON_AddNumberToObject(j, "balance_runs", (double)c.balance_runs);
		cJSON_AddNumberToObject(j, "flights", (double)c.flights);
		cJSON_AddNumberToObject(j, "import_files", (double)c.import_files);
		print_json(j);
	} else {
		printf("%s (schema %d): %zu motors, %zu curves (%zu points), %zu static tests, "
		       "%zu vehicles, %zu balance runs, %zu flights, %zu imported files\n",
		       store_path(st), STORE_SCHEMA_VERSION, c.motors, c.curves, c.points,
		       c.static_tests, c.vehicles, c.balance_runs, c.flights, c.import_files);
	}
	store_close(st);
	return 0;
}

static int do_check(struct db_opts *o)
{
	struct ad_error err = CLI_ERROR;
	struct store *st = open_store(o);

	ad_error_clear(&err);
	if (store_integrity_check(st, &err) < 0)
		cli_die_err(&err);
	printf("%s: ok\n", store_path(st));
	store_close(st);
	return 0;
}

void help_db(FILE *out)
{
	fprintf(out,
		"Usage: aerodaq db [--db PATH] SUBCOMMAND [ARGS] [OPTIONS]\n\n"
		"The motor and vehicle database (SQLite). PATH: --db, else $AERODAQ_DB, else\n"
		"$XDG_DATA_HOME/aerodaq/aerodaq.db (~/.local/share/aerodaq/aerodaq.db).\n\n"
		"Subcommands:\n"
		"  import FILE...            .eng, .rse, thrustcurve-db .json, records .ini\n"
		"                            [--source cert|mfr|user] for .eng/.rse (default user)\n"
		"  export MOTOR --eng|--rse [-o FILE] [--curve ID]\n"
		"  list motors|vehicles|flights|tests|balance [--class K] [--manufacturer M]\n"
		"                            [--source S] [--json]\n"
		"  show [motor|vehicle] NAME [--json]   a motor by designation, common name,\n"
		"                            'MANUFACTURER DESIGNATION' or #ID; a vehicle by name\n"
		"  add-vehicle NAME [KEY=VALUE...]\n"
		"  add-motor MANUFACTURER DESIGNATION [KEY=VALUE...]\n"
		"  add-flight VEHICLE MOTOR [KEY=VALUE...]\n"
		"  edit vehicle|motor|flight NAME|ID KEY=VALUE...\n"
		"  remove motor|vehicle|flight|test|balance NAME|ID\n"
		"  keys [vehicle|motor|flight]   the settable KEYs with units\n"
		"  summary [--json]          record counts\n"
		"  check                     SQLite integrity and foreign-key check\n\n"
		"KEY=VALUE may also be written --KEY VALUE (dashes for underscores).\n"
		"Ambiguous motor names are refused with the candidates listed.\n"
		"Exit status: 0 ok, 1 failure, 2 usage, bad input, not found or ambiguous.\n");
}

int cmd_db(int argc, char **argv)
{
	static const struct option longopts[] = {
		{ "db", required_argument, NULL, 'd' },
		{ "json", no_argument, NULL, 'j' },
		{ "class", required_argument, NULL, 'c' },
		{ "manufacturer", required_argument, NULL, 'm' },
		{ "source", required_argument, NULL, 's' },
		{ "eng", no_argument, NULL, 'e' },
		{ "rse", no_argument, NULL, 'r' },
		{ "output", required_argument, NULL, 'o' },
		{ "curve", required_argument, NULL, 'C' },
		{ NULL, 0, NULL, 0 },
	};
	struct db_opts o = { 0 };
	const char *sub;
	char **args;
	int nargs = 0, ch;

	cli_install_log(0);
	/*
	 * The subcommand's KEY=VALUE and --KEY VALUE settings are not known
	 * to getopt: for the add/edit subcommands only --db and --json are
	 * taken out, the rest is passed on as settings.
	 */
	sub = NULL;
	for (int i = 1; i < argc; i++)
		if (argv[i][0] != '-') {
			sub = argv[i];
			break;
		} else if (strcmp(argv[i], "--db") == 0) {
			i++;
		}
	args = calloc((size_t)argc + 1, sizeof *args);
	if (!args)
		cli_die(1, "out of memory");
	if (sub && (strncmp(sub, "add-", 4) == 0 || strcmp(sub, "edit") == 0)) {
		for (int i = 1; i < argc; i++) {
			if (strcmp(argv[i], "--db") == 0 && i + 1 < argc)
				o.db = argv[++i];
			else if (strncmp(argv[i], "--db=", 5) == 0)
				o.db = argv[i] + 5;
			else if (strcmp(argv[i], "--json") == 0)
				o.json = 1;
			else if (argv[i] != sub || nargs > 0)
				args[nargs++] = argv[i];
		}
	} else {
		opterr = 0;
		while ((ch = getopt_long(argc, argv, "+o:", longopts, NULL)) != -1 || optind < argc) {
			if (ch == -1) {	/* a positional argument: keep it, go on */
				args[nargs++] = argv[optind++];
				continue;
			}
			switch (ch) {
			case 'd': o.db = optarg; break;
			case 'j': o.json = 1; break;
			case 'c': o.klass = optarg; break;
			case 'm': o.manufacturer = optarg; break;
			case 's': o.source = optarg; break;
			case 'e': o.eng = 1; break;
			case 'r': o.rse = 1; break;
			case 'o': o.output = optarg; break;
			case 'C': o.curve_id = cli_long("--curve", optarg, 1, LONG_MAX); break;
			default:
				cli_usage_error("unknown option '%s'", argv[optind - 1]);
			}
		}
		if (nargs > 0)
			sub = args[0];
		if (nargs > 0) {
			memmove(args, args + 1, (size_t)nargs * sizeof *args);
			nargs--;
		}
	}
	if (!sub) {
		free(args);
		cli_usage_error("expected a subcommand (import, export, list, show, add-vehicle, ...)");
	}
	{
		int rc;
		if (strcmp(sub, "import") == 0)
			rc = do_import(&o, nargs, args);
		else if (strcmp(sub, "list") == 0)
			rc = do_list(&o, nargs, args);
		else if (strcmp(sub, "show") == 0)
			rc = do_show(&o, nargs, args);
		else if (strcmp(sub, "export") == 0)
			rc = do_export(&o, nargs, args);
		else if (strcmp(sub, "add-vehicle") == 0)
			rc = do_add_vehicle(&o, nargs, args);
		else if (strcmp(sub, "add-motor") == 0)
			rc = do_add_motor(&o, nargs, args);
		else if (strcmp(sub, "add-flight") == 0)
			rc = do_add_flight(&o, nargs, args);
		else if (strcmp(sub, "edit") == 0)
			rc = do_edit(&o, nargs, args);
		else if (strcmp(sub, "remove") == 0)
			rc = do_remove(&o, nargs, args);
		else if (strcmp(sub, "keys") == 0)
			rc = do_keys(nargs, args);
		else if (strcmp(sub, "summary") == 0)
			rc = do_summary(&o);
		else if (strcmp(sub, "check") == 0)
			rc = do_check(&o);
		else
			cli_usage_error("unknown subcommand '%s'", sub);
		free(args);
		return rc;
	}
}

AD_COMMAND(db, "motor and vehicle database: import, export, list, show, add, edit, remove");
