/*
 * store_test.c - the measurements: static tests (a motor's curve and
 * every number `aerodaq thrust` reports) and balance runs (every number
 * `aerodaq damping` reports), with their provenance (store_records.h).
 */
#include "analysis/db/store_records_int.h"

#include <math.h>
#include <stdio.h>
#include <string.h>
#include <strings.h>

#include "analysis/thrust.h"
#include "common/format/motor.h"
#include "common/util.h"

#define TC(type, flags, name, expr, member) \
	STORE_COL(type, flags, name, expr, store_static_test, member)

static const struct store_col test_cols[] = {
	TC(STORE_INT, STORE_COL_RO, "id", NULL, id),
	TC(STORE_ID, 0, "motor_id", NULL, motor_id),
	TC(STORE_ID, 0, "curve_id", NULL, curve_id),
	TC(STORE_TEXT, STORE_COL_RO, "", "m.manufacturer || ' ' || m.designation", motor_name),
	TC(STORE_TEXT, 0, "rig", NULL, rig),
	TC(STORE_TEXT, 0, "run_path", NULL, run_path),
	TC(STORE_TEXT, 0, "run_sha256", NULL, run_sha256),
	TC(STORE_TEXT, 0, "command", NULL, command),
	TC(STORE_TEXT, 0, "options", NULL, options),
	TC(STORE_TEXT, STORE_COL_CREATED, "created_utc", NULL, created_utc),
	TC(STORE_REAL, 0, "samples", NULL, samples),
	TC(STORE_REAL, 0, "rate_hz", NULL, rate_hz),
	TC(STORE_REAL, 0, "tare_n", NULL, tare_n),
	TC(STORE_REAL, 0, "drift_n_per_s", NULL, drift_n_per_s),
	TC(STORE_REAL, 0, "total_impulse_ns", NULL, total_impulse_ns),
	TC(STORE_REAL, 0, "window_impulse_ns", NULL, window_impulse_ns),
	TC(STORE_REAL, 0, "ignition_time_s", NULL, ignition_time_s),
	TC(STORE_REAL, 0, "burnout_time_s", NULL, burnout_time_s),
	TC(STORE_REAL, 0, "burn_time_s", NULL, burn_time_s),
	TC(STORE_REAL, 0, "average_thrust_n", NULL, average_thrust_n),
	TC(STORE_REAL, 0, "peak_thrust_n", NULL, peak_thrust_n),
	TC(STORE_REAL, 0, "peak_time_s", NULL, peak_time_s),
	TC(STORE_TEXT, 0, "impulse_class", NULL, impulse_class),
	TC(STORE_REAL, 0, "percent_of_class", NULL, percent_of_class),
	TC(STORE_TEXT, 0, "designation", NULL, designation),
	TC(STORE_REAL, 0, "isp_s", NULL, isp_s),
	TC(STORE_REAL, 0, "impulse_uncertainty_ns", NULL, impulse_uncertainty_ns),
	TC(STORE_REAL, 0, "stand_frequency_hz", NULL, stand_frequency_hz),
	TC(STORE_REAL, 0, "noise_rms_n", NULL, noise_rms_n),
	TC(STORE_REAL, 0, "peak_raw_n", NULL, peak_raw_n),
	TC(STORE_TEXT, 0, "comp_source", NULL, comp_source),
	TC(STORE_REAL, 0, "comp_frequency_hz", NULL, comp_frequency_hz),
	TC(STORE_REAL, 0, "comp_damping_ratio", NULL, comp_damping_ratio),
	TC(STORE_REAL, 0, "comp_lowpass_hz", NULL, comp_lowpass_hz),
	TC(STORE_REAL, 0, "complete", NULL, complete),
	TC(STORE_TEXT, 0, "end_reason", NULL, end_reason),
};

const struct store_table store_test_table = {
	"static_tests", "t", "static_tests t JOIN motors m ON m.id = t.motor_id", "static test",
	test_cols, AD_ARRAY_SIZE(test_cols), sizeof(struct store_static_test), NULL,
};

#define BC(type, flags, name, member) STORE_COL(type, flags, name, NULL, store_balance_run, member)

static const struct store_col balance_cols[] = {
	BC(STORE_INT, STORE_COL_RO, "id", id),
	BC(STORE_ID, 0, "vehicle_id", vehicle_id),
	BC(STORE_TEXT, 0, "rig", rig),
	BC(STORE_TEXT, 0, "run_path", run_path),
	BC(STORE_TEXT, 0, "run_sha256", run_sha256),
	BC(STORE_TEXT, 0, "command", command),
	BC(STORE_TEXT, 0, "options", options),
	BC(STORE_REAL, 0, "airspeed_mps", airspeed_mps),
	BC(STORE_REAL, 0, "rho_kg_m3", rho_kg_m3),
	BC(STORE_REAL, 0, "damped_frequency_hz", damped_frequency_hz),
	BC(STORE_REAL, 0, "natural_frequency_hz", natural_frequency_hz),
	BC(STORE_REAL, 0, "damping_rate_per_s", damping_rate_per_s),
	BC(STORE_REAL, 0, "damping_ratio", damping_ratio),
	BC(STORE_REAL, 0, "damping_ratio_stderr", damping_ratio_stderr),
	BC(STORE_REAL, 0, "c1_nm_per_rad", c1_nm_per_rad),
	BC(STORE_REAL, 0, "c2_nms_per_rad", c2_nms_per_rad),
	BC(STORE_REAL, 0, "inertia_kgm2", inertia_kgm2),
	BC(STORE_REAL, 0, "k1_m3", k1_m3),
	BC(STORE_REAL, 0, "k2_m4", k2_m4),
	BC(STORE_REAL, 0, "coulomb_friction_rad", coulomb_friction_rad),
	BC(STORE_REAL, 0, "releases", releases),
	BC(STORE_TEXT_PTR, 0, "result_json", result_json),
	BC(STORE_TEXT, STORE_COL_CREATED, "created_utc", created_utc),
};

const struct store_table store_balance_table = {
	"balance_runs", "b", NULL, "balance run", balance_cols, AD_ARRAY_SIZE(balance_cols),
	sizeof(struct store_balance_run), NULL,
};

/* ---- static tests ---------------------------------------------------- */

/* A new measured motor called name: header from the curve, numbers from r. */
static int measured_motor(const char *name, const struct motor_curve *curve,
			  const struct thrust_result *r, const char *run_path,
			  struct store_motor *m, struct ad_error *err)
{
	const char *full;
	int rc;

	if ((rc = store_name_check("motor name", name, err)) < 0)
		return rc;
	store_motor_init(m);
	ad_strlcpy(m->manufacturer, curve->manufacturer[0] ? curve->manufacturer : "user",
		   sizeof m->manufacturer);
	if ((full = store_manufacturer_alias(m->manufacturer))) {
		ad_strlcpy(m->manufacturer_abbrev, m->manufacturer, sizeof m->manufacturer_abbrev);
		ad_strlcpy(m->manufacturer, full, sizeof m->manufacturer);
	}
	ad_strlcpy(m->designation, name, sizeof m->designation);
	/* "Club F50" given with --mfr Club --name F50: the motor Club, designation F50,
	 * which the lookup finds by the same name and the .eng export can write */
	if (curve->name[0] && strcmp(name, curve->name) != 0) {
		char whole[200];
		snprintf(whole, sizeof whole, "%s %s", m->manufacturer, curve->name);
		if (strcasecmp(whole, name) == 0 ||
		    (m->manufacturer_abbrev[0] &&
		     snprintf(whole, sizeof whole, "%s %s", m->manufacturer_abbrev, curve->name) > 0 &&
		     strcasecmp(whole, name) == 0))
			ad_strlcpy(m->designation, curve->name, sizeof m->designation);
	}
	store_common_name(r->designation[0] ? r->designation : name, m->common_name,
			  sizeof m->common_name);
	ad_strlcpy(m->impulse_class, r->impulse_class, sizeof m->impulse_class);
	m->diameter_mm = curve->diameter_mm > 0 ? curve->diameter_mm : NAN;
	m->length_mm = curve->length_mm > 0 ? curve->length_mm : NAN;
	ad_strlcpy(m->delays, curve->delays, sizeof m->delays);
	m->prop_mass_kg = curve->prop_mass_kg > 0 ? curve->prop_mass_kg : NAN;
	m->total_mass_kg = curve->total_mass_kg > 0 ? curve->total_mass_kg : NAN;
	ad_strlcpy(m->source, "measured", sizeof m->source);
	snprintf(m->note, sizeof m->note, "created by a static test%s%s", run_path ? " of " : "",
		 run_path ? run_path : "");
	return 0;
}

/*
 * What a later test of a measured motor gives for its header (the export's
 * options) fills what the motor does not know yet; what it knows is kept.
 */
static int complete_header(struct store *st, struct store_motor *m,
			   const struct motor_curve *curve, struct ad_error *err)
{
	int changed = 0;

#define FILL(member, value)                          \
	if (isnan(m->member) && (value) > 0) {       \
		m->member = (value);                 \
		changed = 1;                         \
	}
	FILL(diameter_mm, curve->diameter_mm)
	FILL(length_mm, curve->length_mm)
	FILL(prop_mass_kg, curve->prop_mass_kg)
	FILL(total_mass_kg, curve->total_mass_kg)
#undef FILL
	if (!m->delays[0] && curve->delays[0]) {
		ad_strlcpy(m->delays, curve->delays, sizeof m->delays);
		changed = 1;
	}
	return changed ? store_update_motor(st, m, err) : 0;
}

/* The row of a static test: every number of r, the provenance as given. */
static void test_row(const struct thrust_result *r, const struct store_provenance *p,
		     const char *sha, struct store_static_test *t)
{
	memset(t, 0, sizeof *t);
	ad_strlcpy(t->rig, p && p->rig ? p->rig : "", sizeof t->rig);
	ad_strlcpy(t->run_path, p && p->run_path ? p->run_path : "", sizeof t->run_path);
	ad_strlcpy(t->run_sha256, sha, sizeof t->run_sha256);
	ad_strlcpy(t->command, p && p->command ? p->command : "", sizeof t->command);
	ad_strlcpy(t->options, p && p->options ? p->options : "", sizeof t->options);
	t->samples = (double)r->samples;
	t->rate_hz = r->rate_hz;
	t->tare_n = r->tare_n;
	t->drift_n_per_s = r->drift_n_per_s;
	t->total_impulse_ns = r->total_impulse_ns;
	t->window_impulse_ns = r->window_impulse_ns;
	t->ignition_time_s = r->ignition_time_s;
	t->burnout_time_s = r->burnout_time_s;
	t->burn_time_s = r->burn_time_s;
	t->average_thrust_n = r->average_thrust_n;
	t->peak_thrust_n = r->peak_thrust_n;
	t->peak_time_s = r->peak_time_s;
	ad_strlcpy(t->impulse_class, r->impulse_class, sizeof t->impulse_class);
	t->percent_of_class = r->percent_of_class;
	ad_strlcpy(t->designation, r->designation, sizeof t->designation);
	t->isp_s = r->isp_s;
	t->impulse_uncertainty_ns = r->impulse_uncertainty_ns;
	t->stand_frequency_hz = r->stand_frequency_hz;
	t->noise_rms_n = r->noise_rms_n;
	t->peak_raw_n = r->peak_raw_n;
	ad_strlcpy(t->comp_source, r->comp_source, sizeof t->comp_source);
	t->comp_frequency_hz = r->comp_frequency_hz;
	t->comp_damping_ratio = r->comp_damping_ratio;
	t->comp_lowpass_hz = r->comp_lowpass_hz;
	t->complete = r->complete ? 1 : 0;
	ad_strlcpy(t->end_reason, r->end_reason, sizeof t->end_reason);
}

int store_add_static_test(struct store *st, const char *motor_name,
			  const struct motor_curve *curve,
			  const struct thrust_result *r,
			  const struct store_provenance *p,
			  int64_t *test_id, struct ad_error *err)
{
	struct store_static_test t;
	struct store_motor m;
	char sha[65] = "";
	const char *run = p && p->run_path ? p->run_path : NULL;
	int rc;

	if (!motor_name || !curve || !r)
		return ad_error_set(err, AD_ERR_ARG, "store_add_static_test: missing argument");
	if ((rc = store_curve_check(curve, err)) < 0) {
		ad_error_prefix(err, "static test of %s: the curve", motor_name);
		return rc;
	}
	if (run && (rc = store_sha256_file(run, sha, err)) < 0)
		return rc;
	if ((rc = store_tx_begin(st, err)) < 0)
		return rc;
	rc = store_find_motor(st, motor_name, &m, err);
	if (rc == AD_ERR_NOTFOUND)
		rc = measured_motor(motor_name, curve, r, run, &m, err);
	else if (rc == 0 && strcmp(m.source, "measured") == 0)
		rc = complete_header(st, &m, curve, err);
	test_row(r, p, sha, &t);
	/* the curve is measured whatever the motor's own source */
	ad_strlcpy(m.source, "measured", sizeof m.source);
	if (rc == 0)
		rc = store_put_motor(st, &m, curve, "static-test", run ? run : "", sha, 0, NULL,
				     &t.motor_id, &t.curve_id, err);
	if (rc == 0)
		rc = store_row_insert(st, &store_test_table, &t, test_id, err);
	return store_tx_end(st, rc, err);
}

int store_list_static_tests(struct store *st, struct store_static_test **out,
			    size_t *n, struct ad_error *err)
{
	return store_row_list(st, &store_test_table, NULL, NULL, NULL, 0, (void **)out, n, err);
}

int store_get_static_test(struct store *st, int64_t id, struct store_static_test *out,
			  struct ad_error *err)
{
	return store_row_get(st, &store_test_table, id, out, err);
}

int store_find_static_test(struct store *st, int64_t curve_id, const char *run_sha256,
			   struct store_static_test *out, struct ad_error *err)
{
	struct store_arg by_curve = STORE_ARG_I(curve_id), by_run = STORE_ARG_T(run_sha256);

	if (curve_id > 0)
		return store_row_find(st, &store_test_table, "t.curve_id = ?1", &by_curve, 1, out,
				      err);
	if (run_sha256 && run_sha256[0])
		return store_row_find(st, &store_test_table, "t.run_sha256 = ?1", &by_run, 1, out,
				      err);
	return 0;
}

/* ---- balance runs ---------------------------------------------------- */

/* The run's I_L, K1, K2 onto its vehicle, naming the run. */
static int stability_to_vehicle(struct store *st, struct store_vehicle *v,
				const struct store_balance_run *b, int64_t run_id,
				const char *run_path, struct ad_error *err)
{
	if (isfinite(b->inertia_kgm2))
		v->inertia_kgm2 = b->inertia_kgm2;
	if (isfinite(b->k1_m3))
		v->k1_m3 = b->k1_m3;
	if (isfinite(b->k2_m4))
		v->k2_m4 = b->k2_m4;
	snprintf(v->stability_source, sizeof v->stability_source,
		 "balance run #%lld (%.40s, %.1f m/s)", (long long)run_id,
		 run_path ? run_path : "no run file", b->airspeed_mps);
	return store_update_vehicle(st, v, err);
}

int store_add_balance_run(struct store *st, const char *vehicle_name,
			  const struct store_balance_run *b,
			  const struct store_provenance *p, int update_vehicle,
			  int64_t *run_id, struct ad_error *err)
{
	struct store_balance_run row;
	struct store_vehicle v;
	int64_t rid = 0;
	int rc;

	if (!vehicle_name || !b)
		return ad_error_set(err, AD_ERR_ARG, "store_add_balance_run: missing argument");
	row = *b;
	row.run_sha256[0] = '\0';
	if (p && p->run_path && (rc = store_sha256_file(p->run_path, row.run_sha256, err)) < 0)
		return rc;
	ad_strlcpy(row.rig, p && p->rig ? p->rig : "", sizeof row.rig);
	ad_strlcpy(row.run_path, p && p->run_path ? p->run_path : "", sizeof row.run_path);
	ad_strlcpy(row.command, p && p->command ? p->command : "", sizeof row.command);
	ad_strlcpy(row.options, p && p->options ? p->options : "", sizeof row.options);
	if ((rc = store_tx_begin(st, err)) < 0)
		return rc;
	rc = store_find_vehicle(st, vehicle_name, &v, err);
	if (rc == AD_ERR_NOTFOUND && vehicle_name[0] != '#') {
		store_vehicle_init(&v);
		ad_strlcpy(v.name, vehicle_name, sizeof v.name);
		ad_strlcpy(v.note, "created by a balance run", sizeof v.note);
		rc = store_add_vehicle(st, &v, &v.id, err);
	}
	row.vehicle_id = v.id;
	if (rc == 0)
		rc = store_row_insert(st, &store_balance_table, &row, &rid, err);
	if (rc == 0 && update_vehicle)
		rc = stability_to_vehicle(st, &v, b, rid, p ? p->run_path : NULL, err);
	if (rc == 0 && run_id)
		*run_id = rid;
	return store_tx_end(st, rc, err);
}

int store_list_balance_runs(struct store *st, int64_t vehicle_id,
			    struct store_balance_run **out, size_t *n,
			    struct ad_error *err)
{
	struct store_arg a = STORE_ARG_I(vehicle_id);

	return store_row_list(st, &store_balance_table, vehicle_id > 0 ? "b.vehicle_id = ?1" : NULL,
			      NULL, &a, vehicle_id > 0, (void **)out, n, err);
}
