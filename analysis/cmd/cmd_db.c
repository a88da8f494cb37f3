/*
 * cmd_db.c - `aerodaq db`: the motor and vehicle database from the
 * command line (docs/man/aerodaq-db.1, docs/database.md). A thin layer
 * over analysis/db/store.h: parse, call, print.
 */
#include <float.h>
#include <limits.h>
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cjson/cJSON.h>

#include "analysis/cmd/cli.h"
#include "analysis/curve.h"
#include "analysis/db/store.h"
#include "common/format/motor.h"
#include "common/log.h"
#include "common/util.h"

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

#define OFF(f) offsetof(struct db_opts, f)

static const struct cli_opt db_opts[] = {
	{ .name = "db", .type = CLI_STRING, .off = OFF(db), .arg = "PATH",
	  .help = "the database (default $AERODAQ_DB, else "
		  "$XDG_DATA_HOME/aerodaq/aerodaq.db, ~/.local/share/aerodaq/aerodaq.db)" },
	{ .name = "json", .type = CLI_FLAG, .off = OFF(json), .help = "print JSON" },
};

static const struct cli_opt import_opts[] = {
	{ .name = "source", .type = CLI_CHOICE, .choices = "cert|mfr|user", .off = OFF(source),
	  .arg = "cert|mfr|user", .help = "the source of .eng/.rse curves (default user)" },
};

static const struct cli_opt export_opts[] = {
	{ .name = "eng", .type = CLI_FLAG, .off = OFF(eng), .group = 1, .help = "as a RASP .eng file" },
	{ .name = "rse", .type = CLI_FLAG, .off = OFF(rse), .group = 1, .help = "as a RockSim .rse file" },
	{ .name = "output", .short_name = 'o', .type = CLI_STRING, .off = OFF(output), .arg = "FILE",
	  .help = "write FILE (default: stdout)" },
	{ .name = "curve", .type = CLI_INTEGER, .min = 1, .max = (double)LONG_MAX, .off = OFF(curve_id),
	  .arg = "ID", .help = "this curve of the motor (default: its first)" },
};

static const struct cli_opt list_opts[] = {
	{ .name = "class", .type = CLI_STRING, .off = OFF(klass), .arg = "K",
	  .help = "motors of this impulse class" },
	{ .name = "manufacturer", .type = CLI_STRING, .off = OFF(manufacturer), .arg = "M",
	  .help = "motors of this manufacturer" },
	{ .name = "source", .type = CLI_STRING, .off = OFF(source), .arg = "S",
	  .help = "motors from this source (cert, mfr, user, measured, thrustcurve)" },
};

static const struct cli_group export_groups[] = { { 1, NULL, 1, NULL } };

static const struct cli_spec db_subs[] = {
	{ .name = "import", .args = "FILE...", .min_args = 1, .max_args = -1,
	  .args_missing = "db import: expected FILE...",
	  .summary = ".eng, .rse, thrustcurve-db .json, records .ini", .opts = CLI_TABLE(import_opts) },
	{ .name = "export", .args = "MOTOR", .min_args = 1, .max_args = 1,
	  .args_missing = "db export: expected MOTOR", .summary = "a motor's curve as a file",
	  .opts = CLI_TABLE(export_opts), .groups = CLI_TABLE(export_groups) },
	{ .name = "list", .args = "motors|vehicles|flights|tests|balance", .min_args = 1,
	  .max_args = 1, .args_missing = "db list: expected motors, vehicles, flights, tests or balance",
	  .summary = "one line a record", .opts = CLI_TABLE(list_opts) },
	{ .name = "show", .args = "[motor|vehicle] NAME", .min_args = 1, .max_args = 2,
	  .args_missing = "db show: expected [motor|vehicle] NAME",
	  .summary = "a motor by designation, common name, 'MANUFACTURER DESIGNATION' or #ID; a "
		     "vehicle by name" },
	{ .name = "add-vehicle", .args = "NAME [KEY=VALUE...]", .min_args = 1, .max_args = -1,
	  .args_missing = "db add-vehicle: expected NAME [KEY=VALUE...]", .pass_unknown = 1,
	  .summary = "a new vehicle" },
	{ .name = "add-motor", .args = "MANUFACTURER DESIGNATION [KEY=VALUE...]", .min_args = 2,
	  .max_args = -1, .pass_unknown = 1,
	  .args_missing = "db add-motor: expected MANUFACTURER DESIGNATION [KEY=VALUE...]",
	  .summary = "a new motor (source user)" },
	{ .name = "add-flight", .args = "VEHICLE MOTOR [KEY=VALUE...]", .min_args = 2, .max_args = -1,
	  .args_missing = "db add-flight: expected VEHICLE MOTOR [KEY=VALUE...]", .pass_unknown = 1,
	  .summary = "a tracked flight of a vehicle" },
	{ .name = "edit", .args = "vehicle|motor|flight NAME|ID KEY=VALUE...", .min_args = 3,
	  .max_args = -1, .pass_unknown = 1,
	  .args_missing = "db edit: expected vehicle|motor|flight NAME|ID KEY=VALUE...",
	  .summary = "change a record's values" },
	{ .name = "remove", .args = "motor|vehicle|flight|test|balance NAME|ID", .min_args = 2,
	  .max_args = 2, .args_missing = "db remove: expected motor|vehicle|flight|test|balance NAME|ID",
	  .summary = "remove a record (and what hangs on it)" },
	{ .name = "keys", .args = "[vehicle|motor|flight]", .max_args = 1,
	  .summary = "the settable KEYs with units" },
	{ .name = "summary", .max_args = 0, .summary = "record counts" },
	{ .name = "check", .max_args = 0, .summary = "SQLite integrity and foreign-key check" },
};

static const struct cli_spec spec_db = {
	.name = "db",
	.usage = "db [--db PATH] SUBCOMMAND [ARGS] [OPTIONS]",
	.about = "The motor and vehicle database (SQLite).\n",
	.epilog = "KEY=VALUE may also be written --KEY VALUE (dashes for underscores).\n"
		  "Ambiguous motor names are refused with the candidates listed.\n"
		  "Exit status: 0 ok, 1 failure, 2 usage, bad input, not found or ambiguous.\n",
	.opts = CLI_TABLE(db_opts),
	.subs = CLI_TABLE(db_subs),
};

/* ---- JSON ------------------------------------------------------------ */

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
	cli_json_str(o, "manufacturer", m->manufacturer);
	cli_json_str(o, "manufacturer_abbrev", m->manufacturer_abbrev);
	cli_json_str(o, "designation", m->designation);
	cli_json_str(o, "common_name", m->common_name);
	cli_json_str(o, "impulse_class", m->impulse_class[0] ? m->impulse_class
							 : m->curve_impulse_class);
	cli_json_num(o, "diameter_mm", m->diameter_mm);
	cli_json_num(o, "length_mm", m->length_mm);
	cli_json_str(o, "delays", m->delays);
	cli_json_num(o, "prop_mass_kg", m->prop_mass_kg);
	cli_json_num(o, "total_mass_kg", m->total_mass_kg);
	cli_json_str(o, "type", m->type);
	cli_json_str(o, "source", m->source);
	cli_json_str(o, "cert_org", m->cert_org);
	if (stated) {
		cli_json_num(o, "total_impulse_ns", m->total_impulse_ns);
		cli_json_num(o, "burn_time_s", m->burn_time_s);
		cli_json_num(o, "average_thrust_n", m->average_thrust_n);
		cli_json_num(o, "peak_thrust_n", m->peak_thrust_n);
	} else {
		cli_json_num(o, "total_impulse_ns", m->curve_total_impulse_ns);
		cli_json_num(o, "burn_time_s", m->curve_burn_time_s);
		cli_json_num(o, "average_thrust_n", m->curve_average_thrust_n);
		cli_json_num(o, "peak_thrust_n", m->curve_peak_thrust_n);
	}
	/* Isp = I / (m_prop g0) (reference/static-test.md) when not stated. */
	if (!isfinite(isp) && isfinite(m->prop_mass_kg) && m->prop_mass_kg > 0)
		isp = (stated ? m->total_impulse_ns : m->curve_total_impulse_ns) /
		      (m->prop_mass_kg * AD_G0);
	cli_json_num(o, "isp_s", isp);
	cJSON_AddStringToObject(o, "values_from", stated ? "stated" : m->curve_id ? "curve" : "none");
	st = cJSON_AddObjectToObject(o, "stated");
	cli_json_num(st, "total_impulse_ns", m->total_impulse_ns);
	cli_json_num(st, "burn_time_s", m->burn_time_s);
	cli_json_num(st, "average_thrust_n", m->average_thrust_n);
	cli_json_num(st, "peak_thrust_n", m->peak_thrust_n);
	cli_json_num(st, "isp_s", m->isp_s);
	cp = cJSON_AddObjectToObject(o, "computed");
	cli_json_id(cp, "curve_id", m->curve_id);
	cli_json_num(cp, "total_impulse_ns", m->curve_total_impulse_ns);
	cli_json_num(cp, "burn_time_s", m->curve_burn_time_s);
	cli_json_num(cp, "average_thrust_n", m->curve_average_thrust_n);
	cli_json_num(cp, "peak_thrust_n", m->curve_peak_thrust_n);
	cli_json_str(cp, "impulse_class", m->curve_impulse_class);
	cJSON_AddNumberToObject(o, "curves", (double)m->n_curves);
	return o;
}

static cJSON *curve_json(const struct store_curve *c)
{
	cJSON *o = cJSON_CreateObject();

	cJSON_AddNumberToObject(o, "id", (double)c->id);
	cli_json_str(o, "source", c->source);
	cli_json_str(o, "format", c->format);
	cli_json_str(o, "file", c->file_path);
	cli_json_str(o, "file_sha256", c->file_sha256);
	cJSON_AddNumberToObject(o, "points", (double)c->n_points);
	cli_json_num(o, "total_impulse_ns", c->total_impulse_ns);
	cli_json_num(o, "window_impulse_ns", c->window_impulse_ns);
	cli_json_num(o, "burn_time_s", c->burn_time_s);
	cli_json_num(o, "average_thrust_n", c->average_thrust_n);
	cli_json_num(o, "peak_thrust_n", c->peak_thrust_n);
	cli_json_str(o, "impulse_class", c->impulse_class);
	cli_json_str(o, "created_utc", c->created_utc);
	return o;
}

static cJSON *vehicle_json(const struct store_vehicle *v)
{
	cJSON *o = cJSON_CreateObject();

	cJSON_AddNumberToObject(o, "id", (double)v->id);
	cli_json_str(o, "name", v->name);
	cli_json_str(o, "owner", v->owner);
	cli_json_num(o, "diameter_m", v->diameter_m);
	cli_json_num(o, "length_m", v->length_m);
	cli_json_num(o, "empty_mass_kg", v->empty_mass_kg);
	cli_json_num(o, "cg_m", v->cg_m);
	cli_json_num(o, "cp_m", v->cp_m);
	cli_json_num(o, "cd", v->cd);
	cli_json_str(o, "cd_source", v->cd_source);
	cli_json_num(o, "inertia_kgm2", v->inertia_kgm2);
	cli_json_num(o, "k1_m3", v->k1_m3);
	cli_json_num(o, "k2_m4", v->k2_m4);
	cli_json_str(o, "stability_source", v->stability_source);
	cli_json_num(o, "nozzle_cg_m", v->nozzle_cg_m);
	cli_json_num(o, "ref_area_m2", v->ref_area_m2);
	cli_json_num(o, "ref_length_m", v->ref_length_m);
	cli_json_num(o, "mount_diameter_m", v->mount_diameter_m);
	cli_json_num(o, "mount_length_m", v->mount_length_m);
	cli_json_num(o, "guide_length_m", v->guide_length_m);
	cli_json_str(o, "note", v->note);
	cli_json_str(o, "created_utc", v->created_utc);
	cli_json_str(o, "updated_utc", v->updated_utc);
	return o;
}

static cJSON *flight_json(const struct store_flight *f)
{
	cJSON *o = cJSON_CreateObject();

	cJSON_AddNumberToObject(o, "id", (double)f->id);
	cli_json_str(o, "vehicle", f->vehicle_name);
	cJSON_AddNumberToObject(o, "vehicle_id", (double)f->vehicle_id);
	cli_json_str(o, "motor", f->motor_name);
	cli_json_id(o, "motor_id", f->motor_id);
	cli_json_str(o, "date", f->date);
	cli_json_str(o, "site", f->site);
	cli_json_num(o, "site_altitude_m", f->site_altitude_m);
	cli_json_num(o, "site_temperature_c", f->site_temperature_c);
	cli_json_num(o, "delay_s", f->delay_s);
	cli_json_num(o, "liftoff_mass_kg", f->liftoff_mass_kg);
	cli_json_num(o, "diameter_m", f->diameter_m);
	cli_json_num(o, "length_m", f->length_m);
	cli_json_num(o, "apogee_m", f->apogee_m);
	cli_json_num(o, "apogee_error_pct", f->apogee_error_pct);
	cli_json_str(o, "apogee_method", f->apogee_method);
	cli_json_str(o, "source", f->source);
	cli_json_str(o, "note", f->note);
	return o;
}

static cJSON *test_json(const struct store_static_test *t)
{
	cJSON *o = cJSON_CreateObject();

	cJSON_AddNumberToObject(o, "id", (double)t->id);
	cli_json_str(o, "motor", t->motor_name);
	cJSON_AddNumberToObject(o, "motor_id", (double)t->motor_id);
	cJSON_AddNumberToObject(o, "curve_id", (double)t->curve_id);
	cli_json_str(o, "rig", t->rig);
	cli_json_str(o, "run_file", t->run_path);
	cli_json_str(o, "run_sha256", t->run_sha256);
	cli_json_str(o, "command", t->command);
	cli_json_str(o, "options", t->options);
	cli_json_str(o, "created_utc", t->created_utc);
	cli_json_num(o, "samples", t->samples);
	cli_json_num(o, "rate_hz", t->rate_hz);
	cli_json_num(o, "tare_n", t->tare_n);
	cli_json_num(o, "drift_n_per_s", t->drift_n_per_s);
	cli_json_num(o, "total_impulse_ns", t->total_impulse_ns);
	cli_json_num(o, "window_impulse_ns", t->window_impulse_ns);
	cli_json_num(o, "ignition_time_s", t->ignition_time_s);
	cli_json_num(o, "burnout_time_s", t->burnout_time_s);
	cli_json_num(o, "burn_time_s", t->burn_time_s);
	cli_json_num(o, "average_thrust_n", t->average_thrust_n);
	cli_json_num(o, "peak_thrust_n", t->peak_thrust_n);
	cli_json_num(o, "peak_time_s", t->peak_time_s);
	cli_json_str(o, "impulse_class", t->impulse_class);
	cli_json_num(o, "percent_of_class", t->percent_of_class);
	cli_json_str(o, "designation", t->designation);
	cli_json_num(o, "isp_s", t->isp_s);
	cli_json_num(o, "impulse_uncertainty_ns", t->impulse_uncertainty_ns);
	cli_json_num(o, "stand_frequency_hz", t->stand_frequency_hz);
	cli_json_num(o, "noise_rms_n", t->noise_rms_n);
	return o;
}

static cJSON *balance_json(const struct store_balance_run *b)
{
	cJSON *o = cJSON_CreateObject();

	cJSON_AddNumberToObject(o, "id", (double)b->id);
	cJSON_AddNumberToObject(o, "vehicle_id", (double)b->vehicle_id);
	cli_json_num(o, "airspeed_mps", b->airspeed_mps);
	cli_json_num(o, "rho_kg_m3", b->rho_kg_m3);
	cli_json_num(o, "damped_frequency_hz", b->damped_frequency_hz);
	cli_json_num(o, "natural_frequency_hz", b->natural_frequency_hz);
	cli_json_num(o, "damping_rate_per_s", b->damping_rate_per_s);
	cli_json_num(o, "damping_ratio", b->damping_ratio);
	cli_json_num(o, "damping_ratio_stderr", b->damping_ratio_stderr);
	cli_json_num(o, "c1_nm_per_rad", b->c1_nm_per_rad);
	cli_json_num(o, "c2_nms_per_rad", b->c2_nms_per_rad);
	cli_json_num(o, "inertia_kgm2", b->inertia_kgm2);
	cli_json_num(o, "k1_m3", b->k1_m3);
	cli_json_num(o, "k2_m4", b->k2_m4);
	cli_json_num(o, "coulomb_friction_rad", b->coulomb_friction_rad);
	cli_json_num(o, "releases", b->releases);
	cli_json_str(o, "run_file", b->run_path);
	cli_json_str(o, "run_sha256", b->run_sha256);
	cli_json_str(o, "command", b->command);
	cli_json_str(o, "created_utc", b->created_utc);
	return o;
}

/* ---- text output ----------------------------------------------------- */

/*
 * "%.*f" or "-" for an unknown number, in one of the caller's buffers
 * (a struct numtext lives as long as the line it is printed on).
 */
struct numtext {
	char s[12][DBL_MAX_10_EXP + 32];	/* any double in full */
	int n;
};

static const char *num(struct numtext *t, double v, int decimals)
{
	char *b;

	if (!isfinite(v))
		return "-";
	if (t->n >= (int)AD_ARRAY_SIZE(t->s))
		return "?";	/* more numbers on one line than buffers: a programming error */
	b = t->s[t->n++];
	snprintf(b, sizeof(t->s[0]), "%.*f", decimals, v);
	return b;
}

static void print_motor_line(const struct store_motor *m)
{
	struct numtext t = { .n = 0 };
	int stated = has_stated(m);

	printf("%5lld  %-4s %-22.22s %-16.16s %-8.8s %5s %6s %8s %9s %7s %2zu  %s\n",
	       (long long)m->id, m->impulse_class[0] ? m->impulse_class : m->curve_impulse_class,
	       m->manufacturer, m->designation, m->common_name, num(&t, m->diameter_mm, 0),
	       num(&t, m->length_mm, 0),
	       num(&t, stated ? m->average_thrust_n : m->curve_average_thrust_n, 1),
	       num(&t, stated ? m->total_impulse_ns : m->curve_total_impulse_ns, 1),
	       num(&t, stated ? m->burn_time_s : m->curve_burn_time_s, 2), m->n_curves, m->source);
}

static int print_motor(struct store *st, const struct store_motor *m, int json)
{
	struct store_curve *c = NULL;
	struct ad_error err = CLI_ERROR;
	struct numtext t = { .n = 0 };
	size_t n = 0;

	if (store_motor_curves(st, m->id, &c, &n, &err) < 0)
		return cli_fail_err(&err);
	if (json) {
		cJSON *o = motor_json(m), *arr = cJSON_AddArrayToObject(o, "curve_list");
		for (size_t i = 0; i < n; i++)
			cJSON_AddItemToArray(arr, curve_json(&c[i]));
		cli_json_str(o, "note", m->note);
		cli_json_str(o, "case_info", m->case_info);
		cli_json_str(o, "prop_info", m->prop_info);
		cli_json_str(o, "thrustcurve_motor_id", m->tc_motor_id);
		cli_json_str(o, "created_utc", m->created_utc);
		free(c);
		return cli_json_print(o, 1);
	}
	printf("motor #%lld: %s %s", (long long)m->id, m->manufacturer, m->designation);
	if (m->common_name[0])
		printf(" (%s)", m->common_name);
	printf("\n  class %s, %s mm x %s mm, delays %s, propellant %s kg, total %s kg\n",
	       m->impulse_class[0] ? m->impulse_class : m->curve_impulse_class,
	       num(&t, m->diameter_mm, 0), num(&t, m->length_mm, 0), m->delays[0] ? m->delays : "-",
	       num(&t, m->prop_mass_kg, 4), num(&t, m->total_mass_kg, 4));
	printf("  type %s, source %s%s%s\n", m->type[0] ? m->type : "-", m->source,
	       m->cert_org[0] ? ", certified by " : "", m->cert_org);
	t.n = 0;
	printf("  stated:   total impulse %s N s, average thrust %s N, peak %s N, burn time %s s, Isp %s s\n",
	       num(&t, m->total_impulse_ns, 1), num(&t, m->average_thrust_n, 2),
	       num(&t, m->peak_thrust_n, 1), num(&t, m->burn_time_s, 2), num(&t, m->isp_s, 1));
	for (size_t i = 0; i < n; i++) {
		t.n = 0;
		printf("  curve #%lld (%s, %s, %zu points): total impulse %s N s, average thrust %s N, "
		       "peak %s N, burn time %s s, class %s\n    from %s\n",
		       (long long)c[i].id, c[i].source, c[i].format, c[i].n_points,
		       num(&t, c[i].total_impulse_ns, 1), num(&t, c[i].average_thrust_n, 2),
		       num(&t, c[i].peak_thrust_n, 1), num(&t, c[i].burn_time_s, 2), c[i].impulse_class,
		       c[i].file_path[0] ? c[i].file_path : "-");
	}
	if (m->note[0])
		printf("  note: %s\n", m->note);
	free(c);
	return 0;
}

/* The vehicle as text: its values, then its flights and balance runs. */
static void print_vehicle_text(const struct store_vehicle *v, const struct store_flight *fl,
			       size_t nf, const struct store_balance_run *br, size_t nb)
{
	struct numtext t = { .n = 0 };

	printf("vehicle #%lld: %s", (long long)v->id, v->name);
	if (v->owner[0])
		printf(" (%s)", v->owner);
	printf("\n");
	printf("  diameter %s m, length %s m, empty mass %s kg, CG %s m, CP %s m\n",
	       num(&t, v->diameter_m, 4), num(&t, v->length_m, 3), num(&t, v->empty_mass_kg, 3),
	       num(&t, v->cg_m, 3), num(&t, v->cp_m, 3));
	t.n = 0;
	printf("  Cd %s (%s)\n", num(&t, v->cd, 4), v->cd_source[0] ? v->cd_source : "no source");
	printf("  I_L %s kg m^2, K1 %s m^3, K2 %s m^4 (%s), nozzle %s m aft of CG\n",
	       num(&t, v->inertia_kgm2, 6), num(&t, v->k1_m3, 6), num(&t, v->k2_m4, 6),
	       v->stability_source[0] ? v->stability_source : "no source", num(&t, v->nozzle_cg_m, 3));
	t.n = 0;
	printf("  launch guide %s m\n", num(&t, v->guide_length_m, 2));
	if (v->note[0])
		printf("  note: %s\n", v->note);
	for (size_t i = 0; i < nf; i++) {
		t.n = 0;
		printf("  flight #%lld %s: %s%s, apogee %s m +- %s %% (%s), site %s m, %s C\n",
		       (long long)fl[i].id, fl[i].date[0] ? fl[i].date : "-", fl[i].motor_name,
		       fl[i].motor_id ? "" : " (not linked)", num(&t, fl[i].apogee_m, 1),
		       num(&t, fl[i].apogee_error_pct, 1),
		       fl[i].apogee_method[0] ? fl[i].apogee_method : "-",
		       num(&t, fl[i].site_altitude_m, 0), num(&t, fl[i].site_temperature_c, 1));
	}
	for (size_t i = 0; i < nb; i++) {
		t.n = 0;
		printf("  balance run #%lld: %s m/s, zeta %s, fn %s Hz, K1 %s, K2 %s\n",
		       (long long)br[i].id, num(&t, br[i].airspeed_mps, 1),
		       num(&t, br[i].damping_ratio, 4), num(&t, br[i].natural_frequency_hz, 3),
		       num(&t, br[i].k1_m3, 6), num(&t, br[i].k2_m4, 6));
	}
}

static int print_vehicle(struct store *st, const struct store_vehicle *v, int json)
{
	struct store_flight *fl = NULL;
	struct store_balance_run *br = NULL;
	size_t nf = 0, nb = 0;
	struct ad_error err = CLI_ERROR;
	int rc = 0;

	if (store_list_flights(st, v->id, &fl, &nf, &err) < 0 ||
	    store_list_balance_runs(st, v->id, &br, &nb, &err) < 0) {
		rc = cli_fail_err(&err);
	} else if (json) {
		cJSON *o = vehicle_json(v), *a = cJSON_AddArrayToObject(o, "flights"), *b;
		for (size_t i = 0; i < nf; i++)
			cJSON_AddItemToArray(a, flight_json(&fl[i]));
		b = cJSON_AddArrayToObject(o, "balance_runs");
		for (size_t i = 0; i < nb; i++)
			cJSON_AddItemToArray(b, balance_json(&br[i]));
		rc = cli_json_print(o, 1);
	} else {
		print_vehicle_text(v, fl, nf, br, nb);
	}
	free(fl);
	free(br);
	return rc;
}

/* ---- subcommands: each gets the open store and returns the exit status -- */

static int do_import(struct store *st, const struct db_opts *o, int argc, char **argv)
{
	struct ad_error err = CLI_ERROR;
	struct store_import_options opt = { o->source };
	cJSON *arr = o->json ? cJSON_CreateArray() : NULL;

	for (int i = 0; i < argc; i++) {
		struct store_import_result r;
		ad_error_clear(&err);
		if (store_import(st, argv[i], &opt, &r, &err) < 0) {
			cJSON_Delete(arr);
			return cli_fail_err(&err);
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
			cJSON_AddNumberToObject(j, "curves_refused", (double)r.curves_refused);
			cJSON_AddBoolToObject(j, "resumed", r.resumed);
			cJSON_AddItemToArray(arr, j);
		} else if (r.already_imported) {
			printf("%s: already imported (same SHA-256), nothing added\n", argv[i]);
		} else {
			printf("%s (%s): %zu motors added, %zu already stored; %zu curves added, "
			       "%zu already stored; %zu vehicles, %zu flights added; %zu flights linked "
			       "to motors",
			       argv[i], r.kind, r.motors_added, r.motors_skipped, r.curves_added,
			       r.curves_skipped, r.vehicles_added, r.flights_added, r.flights_linked);
			if (r.curves_refused)
				printf("; %zu curves refused (see the warnings)", r.curves_refused);
			printf("%s\n", r.resumed ? "; an interrupted import completed" : "");
		}
	}
	return arr ? cli_json_print(arr, 1) : 0;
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

/* Prints o as the next element and frees it; 0, or 1 out of memory. */
static int json_stream_item(struct json_stream *js, cJSON *o)
{
	if (!o)
		return cli_fail(1, "out of memory");
	fputs(js->n++ ? ",\n" : "\n", stdout);
	if (cJSON_PrintPreallocated(o, js->buf, (int)sizeof(js->buf), 1)) {
		fputs(js->buf, stdout);
	} else {
		char *t = cJSON_Print(o);	/* larger than the buffer */
		if (!t) {
			cJSON_Delete(o);
			return cli_fail(1, "out of memory");
		}
		fputs(t, stdout);
		free(t);
	}
	cJSON_Delete(o);
	return 0;
}

static void json_stream_end(struct json_stream *js)
{
	fputs(js->n ? "\n]\n" : "]\n", stdout);
}

static int list_motors(struct store *st, const struct db_opts *o, struct json_stream *arr)
{
	struct store_motor_filter f = { o->klass, o->manufacturer, o->source, 0 };
	struct store_motor *m;
	struct ad_error err = CLI_ERROR;
	size_t n;
	int rc = 0;

	if (store_list_motors(st, &f, &m, &n, &err) < 0)
		return cli_fail_err(&err);
	if (!arr)
		printf("%5s  %-4s %-22s %-16s %-8s %5s %6s %8s %9s %7s %2s  %s\n", "id", "cls",
		       "manufacturer", "designation", "common", "d_mm", "l_mm", "F_avg_N", "I_tot_Ns",
		       "t_b_s", "c", "source");
	for (size_t i = 0; i < n && !rc; i++) {
		if (arr)
			rc = json_stream_item(arr, motor_json(&m[i]));
		else
			print_motor_line(&m[i]);
	}
	free(m);
	return rc;
}

static int list_vehicles(struct store *st, struct json_stream *arr)
{
	struct store_vehicle *v;
	struct ad_error err = CLI_ERROR;
	size_t n;
	int rc = 0;

	if (store_list_vehicles(st, &v, &n, &err) < 0)
		return cli_fail_err(&err);
	if (!arr)
		printf("%4s  %-26s %8s %7s %9s %6s %9s\n", "id", "name", "diam_m", "len_m", "empty_kg",
		       "cd", "I_L");
	for (size_t i = 0; i < n && !rc; i++) {
		struct numtext t = { .n = 0 };
		if (arr)
			rc = json_stream_item(arr, vehicle_json(&v[i]));
		else
			printf("%4lld  %-26.26s %8s %7s %9s %6s %9s\n", (long long)v[i].id, v[i].name,
			       num(&t, v[i].diameter_m, 4), num(&t, v[i].length_m, 3),
			       num(&t, v[i].empty_mass_kg, 3), num(&t, v[i].cd, 3),
			       num(&t, v[i].inertia_kgm2, 5));
	}
	free(v);
	return rc;
}

static int list_flights(struct store *st, struct json_stream *arr)
{
	struct store_flight *fl;
	struct ad_error err = CLI_ERROR;
	size_t n;
	int rc = 0;

	if (store_list_flights(st, 0, &fl, &n, &err) < 0)
		return cli_fail_err(&err);
	if (!arr)
		printf("%4s  %-10s %-24s %-16s %6s %9s %6s  %s\n", "id", "date", "vehicle", "motor",
		       "linked", "apogee_m", "err_%", "method");
	for (size_t i = 0; i < n && !rc; i++) {
		struct numtext t = { .n = 0 };
		if (arr)
			rc = json_stream_item(arr, flight_json(&fl[i]));
		else
			printf("%4lld  %-10.10s %-24.24s %-16.16s %6s %9s %6s  %s\n", (long long)fl[i].id,
			       fl[i].date, fl[i].vehicle_name, fl[i].motor_name,
			       fl[i].motor_id ? "yes" : "no", num(&t, fl[i].apogee_m, 1),
			       num(&t, fl[i].apogee_error_pct, 1), fl[i].apogee_method);
	}
	free(fl);
	return rc;
}

static int list_tests(struct store *st, struct json_stream *arr)
{
	struct store_static_test *t;
	struct ad_error err = CLI_ERROR;
	size_t n;
	int rc = 0;

	if (store_list_static_tests(st, &t, &n, &err) < 0)
		return cli_fail_err(&err);
	if (!arr)
		printf("%4s  %-24s %-10s %9s %8s %7s %-4s  %s\n", "id", "motor", "design.", "I_tot_Ns",
		       "F_avg_N", "t_b_s", "cls", "run file");
	for (size_t i = 0; i < n && !rc; i++) {
		struct numtext nt = { .n = 0 };
		if (arr)
			rc = json_stream_item(arr, test_json(&t[i]));
		else
			printf("%4lld  %-24.24s %-10.10s %9s %8s %7s %-4s  %s\n", (long long)t[i].id,
			       t[i].motor_name, t[i].designation, num(&nt, t[i].total_impulse_ns, 1),
			       num(&nt, t[i].average_thrust_n, 2), num(&nt, t[i].burn_time_s, 3),
			       t[i].impulse_class, t[i].run_path);
	}
	free(t);
	return rc;
}

static int list_balance(struct store *st, struct json_stream *arr)
{
	struct store_balance_run *b;
	struct ad_error err = CLI_ERROR;
	size_t n;
	int rc = 0;

	if (store_list_balance_runs(st, 0, &b, &n, &err) < 0)
		return cli_fail_err(&err);
	if (!arr)
		printf("%4s %4s %8s %8s %8s %10s %10s\n", "id", "veh", "V_mps", "zeta", "fn_Hz",
		       "K1_m3", "K2_m4");
	for (size_t i = 0; i < n && !rc; i++) {
		struct numtext t = { .n = 0 };
		if (arr)
			rc = json_stream_item(arr, balance_json(&b[i]));
		else
			printf("%4lld %4lld %8s %8s %8s %10s %10s\n", (long long)b[i].id,
			       (long long)b[i].vehicle_id, num(&t, b[i].airspeed_mps, 2),
			       num(&t, b[i].damping_ratio, 4), num(&t, b[i].natural_frequency_hz, 3),
			       num(&t, b[i].k1_m3, 6), num(&t, b[i].k2_m4, 6));
	}
	free(b);
	return rc;
}

static int do_list(struct store *st, const struct db_opts *o, int argc, char **argv)
{
	static const char *const kinds[] = { "motors", "vehicles", "flights", "tests", "balance" };
	struct json_stream js = { 0 }, *arr = NULL;
	size_t k;
	int rc;

	(void)argc;
	for (k = 0; k < AD_ARRAY_SIZE(kinds) && strcmp(argv[0], kinds[k]) != 0; k++)
		;
	if (k == AD_ARRAY_SIZE(kinds))
		return cli_usage("db list: expected motors, vehicles, flights, tests or balance, got '%s'",
				 argv[0]);
	if (o->json)
		arr = json_stream_begin(&js);
	rc = k == 0 ? list_motors(st, o, arr)
	   : k == 1 ? list_vehicles(st, arr)
	   : k == 2 ? list_flights(st, arr)
	   : k == 3 ? list_tests(st, arr)
		    : list_balance(st, arr);
	if (arr && !rc)
		json_stream_end(arr);
	return rc;
}

static int do_show(struct store *st, const struct db_opts *o, int argc, char **argv)
{
	struct store_motor m;
	struct store_vehicle v;
	struct ad_error err = CLI_ERROR, err2 = CLI_ERROR;
	const char *kind = NULL, *name;
	int rc;

	if (argc == 2 && (strcmp(argv[0], "motor") == 0 || strcmp(argv[0], "vehicle") == 0)) {
		kind = argv[0];
		name = argv[1];
	} else if (argc == 1) {
		name = argv[0];
	} else {
		return cli_usage("db show: expected [motor|vehicle] NAME");
	}
	if (!kind || strcmp(kind, "motor") == 0) {
		rc = store_find_motor(st, name, &m, &err);
		if (rc == 0)
			return print_motor(st, &m, o->json);
		if (rc != AD_ERR_NOTFOUND || kind)
			return cli_fail_err(&err);
	}
	rc = store_find_vehicle(st, name, &v, &err2);
	if (rc == 0)
		return print_vehicle(st, &v, o->json);
	if (rc != AD_ERR_NOTFOUND || kind)
		return cli_fail_err(&err2);
	return cli_fail(2, "no motor or vehicle '%s' in %s (try: aerodaq db list motors)", name,
			store_path(st));
}

/*
 * KEY=VALUE, --KEY=VALUE or --KEY VALUE arguments (dashes in KEY read
 * as underscores) applied to a record through the store's field table;
 * 0 or the exit status.
 */
static int apply_settings(enum store_record_kind kind, void *rec, int argc, char **argv)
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
			return cli_usage("expected KEY=VALUE, got '%s' (see aerodaq db keys)", argv[i]);
		}
		for (char *p = key; *p; p++)
			if (*p == '-')
				*p = '_';
		if (store_record_set(kind, rec, key, value, NULL, &err) < 0)
			return cli_fail(2, "%s", err.msg);
	}
	return 0;
}

static int do_add_vehicle(struct store *st, const struct db_opts *o, int argc, char **argv)
{
	struct store_vehicle v;
	struct ad_error err = CLI_ERROR;
	int64_t id;
	int rc;

	(void)o;
	store_vehicle_init(&v);
	if (ad_strlcpy(v.name, argv[0], sizeof v.name) >= sizeof v.name)
		return cli_usage("vehicle name longer than %zu characters", sizeof v.name - 1);
	if ((rc = apply_settings(STORE_REC_VEHICLE, &v, argc - 1, argv + 1)))
		return rc;
	if (store_add_vehicle(st, &v, &id, &err) < 0)
		return cli_fail_err(&err);
	printf("vehicle #%lld '%s' added to %s\n", (long long)id, v.name, store_path(st));
	return 0;
}

static int do_add_motor(struct store *st, const struct db_opts *o, int argc, char **argv)
{
	struct store_motor m;
	struct ad_error err = CLI_ERROR;
	int64_t id;
	int rc;

	(void)o;
	store_motor_init(&m);
	ad_strlcpy(m.manufacturer, argv[0], sizeof m.manufacturer);
	ad_strlcpy(m.designation, argv[1], sizeof m.designation);
	ad_strlcpy(m.source, "user", sizeof m.source);
	if ((rc = apply_settings(STORE_REC_MOTOR, &m, argc - 2, argv + 2)))
		return rc;
	if (store_add_motor(st, &m, &id, &err) < 0)
		return cli_fail_err(&err);
	printf("motor #%lld '%s %s' added to %s\n", (long long)id, m.manufacturer, m.designation,
	       store_path(st));
	return 0;
}

static int do_add_flight(struct store *st, const struct db_opts *o, int argc, char **argv)
{
	struct store_flight f;
	struct store_vehicle v;
	struct ad_error err = CLI_ERROR;
	int64_t id;
	int rc;

	(void)o;
	store_flight_init(&f);
	ad_strlcpy(f.motor_name, argv[1], sizeof f.motor_name);
	if ((rc = apply_settings(STORE_REC_FLIGHT, &f, argc - 2, argv + 2)))
		return rc;
	if (store_find_vehicle(st, argv[0], &v, &err) < 0)
		return cli_fail_err(&err);
	f.vehicle_id = v.id;
	if (store_add_flight(st, &f, &id, &err) < 0)
		return cli_fail_err(&err);
	printf("flight #%lld of '%s' added to %s\n", (long long)id, v.name, store_path(st));
	return 0;
}

/* "12" or "#12" into *id; 0 or 2. */
static int parse_id(const char *what, const char *s, long *id)
{
	if (s[0] == '#')
		s++;
	if (ad_parse_long(s, id) < 0 || *id <= 0)
		return cli_usage("%s: expected an id (a number or #N), got '%s'", what, s);
	return 0;
}

static int edit_flight(struct store *st, const char *which, int argc, char **argv,
		       struct ad_error *err)
{
	struct store_flight f;
	char before[64];
	long id;
	int rc;

	if ((rc = parse_id("db edit flight", which, &id)))
		return rc;
	if (store_get_flight(st, id, &f, err) < 0)
		return cli_fail_err(err);
	ad_strlcpy(before, f.motor_name, sizeof before);
	if ((rc = apply_settings(STORE_REC_FLIGHT, &f, argc, argv)))
		return rc;
	if (strcmp(before, f.motor_name) != 0)
		f.motor_id = 0;	/* a new motor name is resolved again */
	return store_update_flight(st, &f, err) < 0 ? cli_fail_err(err) : 0;
}

static int do_edit(struct store *st, const struct db_opts *o, int argc, char **argv)
{
	struct ad_error err = CLI_ERROR;
	int rc;

	(void)o;
	if (strcmp(argv[0], "vehicle") == 0) {
		struct store_vehicle v;
		if (store_find_vehicle(st, argv[1], &v, &err) < 0)
			return cli_fail_err(&err);
		if ((rc = apply_settings(STORE_REC_VEHICLE, &v, argc - 2, argv + 2)))
			return rc;
		rc = store_update_vehicle(st, &v, &err) < 0 ? cli_fail_err(&err) : 0;
	} else if (strcmp(argv[0], "motor") == 0) {
		struct store_motor m;
		if (store_find_motor(st, argv[1], &m, &err) < 0)
			return cli_fail_err(&err);
		if ((rc = apply_settings(STORE_REC_MOTOR, &m, argc - 2, argv + 2)))
			return rc;
		rc = store_update_motor(st, &m, &err) < 0 ? cli_fail_err(&err) : 0;
	} else if (strcmp(argv[0], "flight") == 0) {
		rc = edit_flight(st, argv[1], argc - 2, argv + 2, &err);
	} else {
		return cli_usage("db edit: expected vehicle, motor or flight, got '%s'", argv[0]);
	}
	if (rc == 0)
		printf("%s %s updated\n", argv[0], argv[1]);
	return rc;
}

static int do_remove(struct store *st, const struct db_opts *o, int argc, char **argv)
{
	struct ad_error err = CLI_ERROR;
	long id = 0;
	int rc = 0;

	(void)o;
	(void)argc;
	if (strcmp(argv[0], "motor") == 0) {
		struct store_motor m;
		if (store_find_motor(st, argv[1], &m, &err) < 0)
			return cli_fail_err(&err);
		rc = store_remove(st, STORE_REC_MOTOR, m.id, &err);
	} else if (strcmp(argv[0], "vehicle") == 0) {
		struct store_vehicle v;
		if (store_find_vehicle(st, argv[1], &v, &err) < 0)
			return cli_fail_err(&err);
		rc = store_remove(st, STORE_REC_VEHICLE, v.id, &err);
	} else if (strcmp(argv[0], "flight") == 0 || strcmp(argv[0], "test") == 0 ||
		   strcmp(argv[0], "balance") == 0) {
		char what[32];
		snprintf(what, sizeof(what), "db remove %s", argv[0]);
		if ((rc = parse_id(what, argv[1], &id)))
			return rc;
		rc = store_remove(st, argv[0][0] == 'f' ? STORE_REC_FLIGHT
				  : argv[0][0] == 't' ? STORE_REC_TEST : STORE_REC_BALANCE, id, &err);
	} else {
		return cli_usage("db remove: expected motor, vehicle, flight, test or balance, got '%s'",
				 argv[0]);
	}
	if (rc < 0)
		return cli_fail_err(&err);
	printf("%s %s removed\n", argv[0], argv[1]);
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

/* The error of a write to the temporary file: name the motor, and stdout for the file. */
static int export_failed(struct ad_error *err, const char *tmp, const struct store_motor *m)
{
	char *at = strstr(err->msg, tmp);

	if (at) {
		char rest[sizeof err->msg];
		ad_strlcpy(rest, at + strlen(tmp), sizeof rest);
		snprintf(at, sizeof err->msg - (size_t)(at - err->msg), "stdout%s", rest);
	}
	ad_error_prefix(err, "%s %s", m->manufacturer, m->designation);
	return cli_fail_err(err);
}

static int do_export(struct store *st, const struct db_opts *o, int argc, char **argv)
{
	struct store_motor m;
	struct ad_error err = CLI_ERROR;
	char tmpdir[] = "/tmp/aerodaq-export-XXXXXX", tmp[64] = "/tmp/aerodaq-export-XXXXXX";
	const char *path = o->output;
	int rc;

	(void)argc;
	if (o->eng + o->rse != 1)
		return cli_usage("db export: give exactly one of --eng or --rse");
	if (store_find_motor(st, argv[0], &m, &err) < 0)
		return cli_fail_err(&err);
	if (!path || strcmp(path, "-") == 0) {
		/* a fresh directory: the writers create their file, they replace none */
		if (!mkdtemp(tmpdir))
			return cli_fail(1, "cannot create a temporary directory");
		snprintf(tmp, sizeof tmp, "%s/export", tmpdir);
		path = tmp;
	}
	rc = store_export(st, m.id, o->curve_id, o->eng ? STORE_EXPORT_ENG : STORE_EXPORT_RSE,
			  path, &err);
	if (rc == 0 && path == tmp)
		copy_to_stdout(tmp);
	if (path == tmp) {
		unlink(tmp);
		rmdir(tmpdir);
	}
	if (rc < 0)
		return export_failed(&err, tmp, &m);
	if (path != tmp)
		fprintf(stderr, "aerodaq db: %s %s written to %s\n", m.manufacturer, m.designation,
			path);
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

static int do_summary(struct store *st, const struct db_opts *o, int argc, char **argv)
{
	struct store_counts c;
	struct ad_error err = CLI_ERROR;

	(void)argc;
	(void)argv;
	if (store_count(st, &c, &err) < 0)
		return cli_fail_err(&err);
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
		cJSON_AddNumberToObject(j, "imports_incomplete", (double)c.imports_incomplete);
		return cli_json_print(j, 1);
	}
	printf("%s (schema %d): %zu motors, %zu curves (%zu points), %zu static tests, "
	       "%zu vehicles, %zu balance runs, %zu flights, %zu imported files\n",
	       store_path(st), STORE_SCHEMA_VERSION, c.motors, c.curves, c.points,
	       c.static_tests, c.vehicles, c.balance_runs, c.flights, c.import_files);
	if (c.imports_incomplete)
		printf("  %zu interrupted import(s): import the same file again to complete it\n",
		       c.imports_incomplete);
	return 0;
}

static int do_check(struct store *st, const struct db_opts *o, int argc, char **argv)
{
	struct ad_error err = CLI_ERROR;

	(void)o;
	(void)argc;
	(void)argv;
	if (store_integrity_check(st, &err) < 0)
		return cli_fail_err(&err);
	printf("%s: ok\n", store_path(st));
	{
		struct store_counts c;
		if (store_count(st, &c, &err) < 0)
			return cli_fail_err(&err);
		if (c.imports_incomplete)
			printf("%s: %zu interrupted import(s); import the same file again to complete "
			       "it\n", store_path(st), c.imports_incomplete);
	}
	return 0;
}

/* The subcommands on an open store, by name (keys needs none). */
static const struct {
	const char *name;
	int (*run)(struct store *st, const struct db_opts *o, int argc, char **argv);
} db_runs[] = {
	{ "import", do_import }, { "export", do_export }, { "list", do_list },
	{ "show", do_show }, { "add-vehicle", do_add_vehicle }, { "add-motor", do_add_motor },
	{ "add-flight", do_add_flight }, { "edit", do_edit }, { "remove", do_remove },
	{ "summary", do_summary }, { "check", do_check },
};

/* What needs no database: the kind a subcommand takes, --eng or --rse; 0 or 2. */
static int precheck(const struct cli_parsed *p, const struct db_opts *o)
{
	static const struct {
		const char *sub, *kinds, *msg;
	} first[] = {
		{ "list", "motors|vehicles|flights|tests|balance",
		  "db list: expected motors, vehicles, flights, tests or balance, got '%s'" },
		{ "edit", "vehicle|motor|flight", "db edit: expected vehicle, motor or flight, got '%s'" },
		{ "remove", "motor|vehicle|flight|test|balance",
		  "db remove: expected motor, vehicle, flight, test or balance, got '%s'" },
	};

	if (strcmp(p->sub->name, "export") == 0 && o->eng + o->rse != 1)
		return cli_usage("db export: give exactly one of --eng or --rse");
	for (size_t i = 0; i < AD_ARRAY_SIZE(first); i++) {
		const char *k = first[i].kinds, *w;
		size_t l;
		int ok = 0;
		if (strcmp(p->sub->name, first[i].sub) != 0 || p->n_args < 1)
			continue;
		w = p->args[0];
		l = strlen(w);
		for (const char *c = k; *c; c += strcspn(c, "|"), c += *c == '|')
			ok |= strncmp(c, w, l) == 0 && (c[l] == '|' || c[l] == '\0');
		if (!ok)
			return cli_usage(first[i].msg, w);
	}
	return 0;
}

int cmd_db(int argc, char **argv)
{
	struct db_opts o = { 0 };
	struct cli_parsed p;
	struct store *st = NULL;
	int rc;

	if ((rc = cli_parse(&spec_db, argc, argv, &o, &p)))
		return rc;
	rc = precheck(&p, &o);	/* a usage error opens (creates) no database */
	if (!rc && strcmp(p.sub->name, "keys") == 0) {
		rc = do_keys(p.n_args, p.args);
	} else if (!rc && (rc = cli_store_open(o.db, &st)) == 0) {
		for (size_t i = 0; i < AD_ARRAY_SIZE(db_runs); i++)
			if (strcmp(db_runs[i].name, p.sub->name) == 0)
				rc = db_runs[i].run(st, &o, p.n_args, p.args);
		store_close(st);
	}
	cli_parsed_free(&p);
	return rc;
}

AD_COMMAND(db, "motor and vehicle database: import, export, list, show, add, edit, remove");
