/*
 * store_vehicle.c - vehicles and their flights (store_records.h).
 */
#include "analysis/db/store_records_int.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "common/log.h"
#include "common/util.h"

#define VC(type, flags, name, member) STORE_COL(type, flags, name, NULL, store_vehicle, member)

static const struct store_col vehicle_cols[] = {
	VC(STORE_INT, STORE_COL_RO, "id", id),
	VC(STORE_TEXT, 0, "name", name),
	VC(STORE_TEXT, 0, "owner", owner),
	VC(STORE_REAL, 0, "diameter_m", diameter_m),
	VC(STORE_REAL, 0, "length_m", length_m),
	VC(STORE_REAL, 0, "empty_mass_kg", empty_mass_kg),
	VC(STORE_REAL, 0, "cg_m", cg_m),
	VC(STORE_REAL, 0, "cp_m", cp_m),
	VC(STORE_REAL, 0, "cd", cd),
	VC(STORE_TEXT, 0, "cd_source", cd_source),
	VC(STORE_REAL, 0, "inertia_kgm2", inertia_kgm2),
	VC(STORE_REAL, 0, "k1_m3", k1_m3),
	VC(STORE_REAL, 0, "k2_m4", k2_m4),
	VC(STORE_TEXT, 0, "stability_source", stability_source),
	VC(STORE_REAL, 0, "nozzle_cg_m", nozzle_cg_m),
	VC(STORE_REAL, 0, "ref_area_m2", ref_area_m2),
	VC(STORE_REAL, 0, "ref_length_m", ref_length_m),
	VC(STORE_REAL, 0, "mount_diameter_m", mount_diameter_m),
	VC(STORE_REAL, 0, "mount_length_m", mount_length_m),
	VC(STORE_REAL, 0, "guide_length_m", guide_length_m),
	VC(STORE_TEXT, 0, "note", note),
	VC(STORE_TEXT, STORE_COL_CREATED, "created_utc", created_utc),
	VC(STORE_TEXT, STORE_COL_UPDATED, "updated_utc", updated_utc),
	VC(STORE_ID, STORE_COL_NOUPDATE, "import_file_id", import_file_id),
};

static void vehicle_init(void *rec)
{
	store_vehicle_init(rec);
}

const struct store_table store_vehicle_table = {
	"vehicles", "v", NULL, "vehicle", vehicle_cols, AD_ARRAY_SIZE(vehicle_cols),
	sizeof(struct store_vehicle), vehicle_init,
};

#define FC(type, flags, name, expr, member) STORE_COL(type, flags, name, expr, store_flight, member)

static const struct store_col flight_cols[] = {
	FC(STORE_INT, STORE_COL_RO, "id", NULL, id),
	FC(STORE_ID, 0, "vehicle_id", NULL, vehicle_id),
	FC(STORE_ID, 0, "motor_id", NULL, motor_id),
	FC(STORE_TEXT, STORE_COL_RO, "", "v.name", vehicle_name),
	FC(STORE_TEXT, 0, "motor_name", NULL, motor_name),
	FC(STORE_TEXT, 0, "date", NULL, date),
	FC(STORE_TEXT, 0, "site", NULL, site),
	FC(STORE_REAL, 0, "site_altitude_m", NULL, site_altitude_m),
	FC(STORE_REAL, 0, "site_temperature_c", NULL, site_temperature_c),
	FC(STORE_REAL, 0, "delay_s", NULL, delay_s),
	FC(STORE_REAL, 0, "liftoff_mass_kg", NULL, liftoff_mass_kg),
	FC(STORE_REAL, 0, "diameter_m", NULL, diameter_m),
	FC(STORE_REAL, 0, "length_m", NULL, length_m),
	FC(STORE_REAL, 0, "apogee_m", NULL, apogee_m),
	FC(STORE_REAL, 0, "apogee_error_pct", NULL, apogee_error_pct),
	FC(STORE_TEXT, 0, "apogee_method", NULL, apogee_method),
	FC(STORE_TEXT, 0, "source", NULL, source),
	FC(STORE_TEXT, 0, "note", NULL, note),
	FC(STORE_TEXT, STORE_COL_CREATED, "created_utc", NULL, created_utc),
	FC(STORE_ID, STORE_COL_NOUPDATE, "import_file_id", NULL, import_file_id),
};

static void flight_init(void *rec)
{
	store_flight_init(rec);
}

const struct store_table store_flight_table = {
	"flights", "f", "flights f JOIN vehicles v ON v.id = f.vehicle_id", "flight",
	flight_cols, AD_ARRAY_SIZE(flight_cols), sizeof(struct store_flight), flight_init,
};

/* ---- vehicles -------------------------------------------------------- */

void store_vehicle_init(struct store_vehicle *v)
{
	memset(v, 0, sizeof *v);
	v->diameter_m = v->length_m = v->empty_mass_kg = v->cg_m = v->cp_m = v->cd = NAN;
	v->inertia_kgm2 = v->k1_m3 = v->k2_m4 = v->nozzle_cg_m = NAN;
	v->ref_area_m2 = v->ref_length_m = v->mount_diameter_m = v->mount_length_m = NAN;
	v->guide_length_m = NAN;
}

/*
 * "#ID". A vehicle stored under that very name before names could not
 * begin with '#' makes it ambiguous: say so rather than pick one.
 */
static int vehicle_by_id(struct store *st, const char *name, struct store_vehicle *out,
			 struct ad_error *err)
{
	struct store_arg a = STORE_ARG_T(name);
	struct store_vehicle named;
	long id;
	int rc;

	if (ad_parse_long(name + 1, &id) < 0 || id <= 0)
		return ad_error_set(err, AD_ERR_ARG, "vehicle '%s': expected #ID", name);
	rc = store_row_find(st, &store_vehicle_table, "v.name = ?1", &a, 1, &named, err);
	if (rc < 0)
		return rc;
	if (rc == 1 && named.id != id)
		return ad_error_set(err, AD_ERR_AMBIGUOUS,
				    "vehicle '%s' is ambiguous: the id of vehicle #%ld and the name of vehicle #%lld "
				    "(stored before names could not begin with '#'); rename that one "
				    "with aerodaq db edit vehicle '#%lld' name=...",
				    name, id, (long long)named.id, (long long)named.id);
	return store_row_get(st, &store_vehicle_table, id, out, err);
}

int store_find_vehicle(struct store *st, const char *name, struct store_vehicle *out,
		       struct ad_error *err)
{
	struct store_arg a = STORE_ARG_T(name);
	int rc;

	if (!name || !*name)
		return ad_error_set(err, AD_ERR_ARG, "empty vehicle name");
	if (name[0] == '#')
		return vehicle_by_id(st, name, out, err);
	rc = store_row_find(st, &store_vehicle_table, "v.name = ?1", &a, 1, out, err);
	if (rc == 0)
		return ad_error_set(err, AD_ERR_NOTFOUND,
				    "no vehicle '%s' in %s (try: aerodaq db list vehicles)", name,
				    store_path(st));
	return rc < 0 ? rc : 0;
}

int store_list_vehicles(struct store *st, struct store_vehicle **out, size_t *n,
			struct ad_error *err)
{
	return store_row_list(st, &store_vehicle_table, NULL, "v.name", NULL, 0, (void **)out, n,
			      err);
}

int store_add_vehicle(struct store *st, const struct store_vehicle *v, int64_t *id,
		      struct ad_error *err)
{
	int rc = store_record_validate(STORE_REC_VEHICLE, v, err);

	if (rc < 0 || (rc = store_tx_begin(st, err)) < 0)
		return rc;
	rc = store_row_insert(st, &store_vehicle_table, v, id, err);
	if (rc == AD_ERR_ARG)
		rc = ad_error_set(err, AD_ERR_ARG, "vehicle '%s' already exists (use db edit)",
				  v->name);
	return store_tx_end(st, rc, err);
}

int store_update_vehicle(struct store *st, const struct store_vehicle *v,
			 struct ad_error *err)
{
	int rc = store_record_validate(STORE_REC_VEHICLE, v, err);

	if (rc < 0 || (rc = store_tx_begin(st, err)) < 0)
		return rc;
	rc = store_row_update(st, &store_vehicle_table, v, v->id, err);
	if (rc == AD_ERR_ARG)
		rc = ad_error_set(err, AD_ERR_ARG, "vehicle '%s' already exists", v->name);
	return store_tx_end(st, rc, err);
}

int store_set_vehicle_cd(struct store *st, int64_t vehicle_id, double cd,
			 const char *cd_source, struct ad_error *err)
{
	struct store_vehicle v;
	int rc;

	if (!isfinite(cd) || cd <= 0 || cd > 10)
		return ad_error_set(err, AD_ERR_RANGE, "Cd %g: expected 0 < Cd <= 10", cd);
	if ((rc = store_tx_begin(st, err)) < 0)
		return rc;
	rc = store_row_get(st, &store_vehicle_table, vehicle_id, &v, err);
	if (rc == 0) {
		v.cd = cd;
		ad_strlcpy(v.cd_source, cd_source ? cd_source : "", sizeof v.cd_source);
		rc = store_row_update(st, &store_vehicle_table, &v, v.id, err);
	}
	return store_tx_end(st, rc, err);
}

/* ---- flights --------------------------------------------------------- */

void store_flight_init(struct store_flight *f)
{
	memset(f, 0, sizeof *f);
	f->site_altitude_m = f->site_temperature_c = f->delay_s = f->liftoff_mass_kg = NAN;
	f->diameter_m = f->length_m = f->apogee_m = f->apogee_error_pct = NAN;
}

/* The motor of a flight: its id, or its name if that resolves to one motor. */
static int flight_motor(struct store *st, const struct store_flight *f, int64_t *motor_id,
			struct ad_error *err)
{
	struct store_motor m;
	struct ad_error e2 = AD_ERROR_INIT(ad_error_log(err));
	int rc;

	*motor_id = f->motor_id;
	if (f->motor_id > 0 || !f->motor_name[0])
		return 0;
	rc = store_find_motor(st, f->motor_name, &m, &e2);
	if (rc == 0)
		*motor_id = m.id;
	else if (rc == AD_ERR_NOTFOUND || rc == AD_ERR_AMBIGUOUS || rc == AD_ERR_ARG)
		ad_info(err, "flight motor '%s' kept as text: %s", f->motor_name, e2.msg);
	else
		return ad_error_set(err, rc, "%s", e2.msg);
	return 0;
}

/* Validates, resolves the motor and writes f (insert: id 0). */
static int write_flight(struct store *st, const struct store_flight *f, int64_t id,
			int64_t *new_id, struct ad_error *err)
{
	struct store_flight row = *f;
	int rc;

	if (row.vehicle_id <= 0)
		return ad_error_set(err, AD_ERR_ARG, "a flight needs a vehicle");
	if (row.motor_id <= 0 && !row.motor_name[0])
		return ad_error_set(err, AD_ERR_ARG, "a flight needs a motor (id or name)");
	if ((rc = store_record_validate(STORE_REC_FLIGHT, &row, err)) < 0 ||
	    (rc = flight_motor(st, f, &row.motor_id, err)) < 0)
		return rc;
	rc = id ? store_row_update(st, &store_flight_table, &row, id, err)
		: store_row_insert(st, &store_flight_table, &row, new_id, err);
	if (rc == AD_ERR_NOTFOUND && !id)
		rc = ad_error_set(err, AD_ERR_NOTFOUND, "flight: no vehicle #%lld or motor #%lld",
				  (long long)row.vehicle_id, (long long)row.motor_id);
	return rc;
}

int store_add_flight(struct store *st, const struct store_flight *f, int64_t *id,
		     struct ad_error *err)
{
	int rc = store_tx_begin(st, err);

	if (rc < 0)
		return rc;
	rc = write_flight(st, f, 0, id, err);
	return store_tx_end(st, rc, err);
}

int store_update_flight(struct store *st, const struct store_flight *f,
			struct ad_error *err)
{
	struct store_flight row = *f, cur;
	struct store_vehicle v;
	int rc = store_tx_begin(st, err);

	if (rc < 0)
		return rc;
	rc = store_get_flight(st, f->id, &cur, err);
	/* a new vehicle name moves the flight: it must name a vehicle */
	if (rc == 0 && f->vehicle_name[0] && strcasecmp(f->vehicle_name, cur.vehicle_name) != 0) {
		rc = store_find_vehicle(st, f->vehicle_name, &v, err);
		if (rc == 0)
			row.vehicle_id = v.id;
		else
			ad_error_prefix(err, "flight #%lld", (long long)f->id);
	}
	if (rc == 0)
		rc = write_flight(st, &row, f->id, NULL, err);
	return store_tx_end(st, rc, err);
}

int store_get_flight(struct store *st, int64_t id, struct store_flight *out,
		     struct ad_error *err)
{
	return store_row_get(st, &store_flight_table, id, out, err);
}

int store_list_flights(struct store *st, int64_t vehicle_id, struct store_flight **out,
		       size_t *n, struct ad_error *err)
{
	struct store_arg a = STORE_ARG_I(vehicle_id);

	return store_row_list(st, &store_flight_table, vehicle_id > 0 ? "f.vehicle_id = ?1" : NULL,
			      "f.date, f.id", &a, vehicle_id > 0, (void **)out, n, err);
}

int store_flight_exists(struct store *st, const struct store_flight *f, int *exists,
			struct ad_error *err)
{
	struct store_stmt *s;
	int rc = store_prepare(st, "SELECT 1 FROM flights WHERE vehicle_id = ?1 AND date = ?2"
				   " AND motor_name = ?3 AND apogee_m IS ?4", &s, err);

	if (rc < 0)
		return rc;
	store_bind_int(s, 1, f->vehicle_id);
	store_bind_text(s, 2, f->date);
	store_bind_text(s, 3, f->motor_name);
	store_bind_real(s, 4, f->apogee_m);
	rc = store_step(st, s, "flight lookup", err);
	*exists = rc == 1;
	store_release(st, s);
	return rc < 0 ? rc : 0;
}

int store_set_import_file(struct store *st, enum store_record_kind kind, int64_t id,
			  int64_t file_id, struct ad_error *err)
{
	struct store_stmt *s;
	int rc = store_prepare(st, kind == STORE_REC_VEHICLE
					   ? "UPDATE vehicles SET import_file_id = ?1 WHERE id = ?2"
					   : "UPDATE flights SET import_file_id = ?1 WHERE id = ?2",
			       &s, err);

	if (rc < 0)
		return rc;
	store_bind_id(s, 1, file_id);
	store_bind_int(s, 2, id);
	rc = store_step(st, s, "import provenance", err);
	store_release(st, s);
	return rc;
}

int store_link_flights(struct store *st, size_t *linked, struct ad_error *err)
{
	struct store_flight *fl = NULL;
	size_t n = 0;
	int rc;

	*linked = 0;
	rc = store_row_list(st, &store_flight_table, "f.motor_id IS NULL AND f.motor_name <> ''",
			    NULL, NULL, 0, (void **)&fl, &n, err);
	for (size_t i = 0; i < n && rc == 0; i++) {
		struct store_motor m;
		struct ad_error e2 = AD_ERROR_INIT(ad_error_log(err));
		struct store_stmt *s;
		if (store_find_motor(st, fl[i].motor_name, &m, &e2) != 0)
			continue;
		if ((rc = store_prepare(st, "UPDATE flights SET motor_id = ?1 WHERE id = ?2", &s,
					err)) < 0)
			break;
		store_bind_int(s, 1, m.id);
		store_bind_int(s, 2, fl[i].id);
		if ((rc = store_step(st, s, "link flight", err)) == 0)
			(*linked)++;
		store_release(st, s);
	}
	free(fl);
	return rc;
}
