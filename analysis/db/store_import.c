/*
 * store_import.c - `db import` (store_import.h): which reader a file
 * needs, the plan it reads checked before anything is written, and the
 * plan written in bounded batches that an interrupted import resumes.
 */
#include "analysis/db/store_import_int.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <unistd.h>

#include "common/log.h"
#include "common/util.h"

/* ---- the plan -------------------------------------------------------- */

struct import_item *import_plan_add(struct import_plan *p, enum import_item_kind kind,
				    size_t line)
{
	struct import_item *it;

	if (p->n == p->cap) {
		size_t nc = p->cap ? 2 * p->cap : 64;
		struct import_item *a = realloc(p->items, nc * sizeof *a);
		if (!a)
			return NULL;
		p->items = a;
		p->cap = nc;
	}
	it = &p->items[p->n++];
	memset(it, 0, sizeof *it);
	it->kind = kind;
	it->line = line;
	if (kind == ITEM_MOTOR) {
		store_motor_init(&it->u.motor.m);
		motor_curve_init(&it->u.motor.curve);
	} else if (kind == ITEM_VEHICLE) {
		store_vehicle_init(&it->u.v);
	} else {
		store_flight_init(&it->u.f);
	}
	return it;
}

void import_plan_free(struct import_plan *p)
{
	for (size_t i = 0; i < p->n; i++)
		if (p->items[i].kind == ITEM_MOTOR)
			motor_curve_free(&p->items[i].u.motor.curve);
	free(p->items);
	p->items = NULL;
	p->n = p->cap = 0;
}

/* What a file is: by extension, then by its first non-blank byte. */
static const char *import_kind(const char *path, struct ad_error *err)
{
	const char *dot = strrchr(path, '.');
	unsigned char head[3];
	FILE *f;
	int c;

	if (dot && strcasecmp(dot, ".eng") == 0)
		return "RASP";
	if (dot && strcasecmp(dot, ".rse") == 0)
		return "RockSim";
	if (dot && strcasecmp(dot, ".ini") == 0)
		return "aerodaq-records";
	if (!(f = fopen(path, "rb"))) {
		ad_error_set(err, AD_ERR_IO, "%s: %s", path, strerror(errno));
		return NULL;
	}
	if (fread(head, 1, 3, f) != 3 || memcmp(head, IMPORT_UTF8_BOM, 3) != 0)
		rewind(f);
	while ((c = fgetc(f)) != EOF && (c == ' ' || c == '\t' || c == '\n' || c == '\r'))
		;
	fclose(f);
	if (c == '[')	/* a JSON array, whatever the extension */
		return "thrustcurve-db";
	ad_error_set(err, AD_ERR_FORMAT,
		     "%s:1: expected a RASP .eng, RockSim .rse, thrustcurve-db .json or aerodaq "
		     "records .ini file",
		     path);
	return NULL;
}

/*
 * Every flight of a records file names a vehicle of the file (before it)
 * or of the database: checked before anything is written.
 */
static int check_flight_vehicles(struct store *st, const struct import_plan *p,
				 struct ad_error *err)
{
	for (size_t i = 0; i < p->n; i++) {
		const struct import_item *it = &p->items[i];
		struct store_vehicle v;
		struct ad_error e2 = AD_ERROR_INIT(ad_error_log(err));
		int found = 0, rc;
		if (it->kind != ITEM_FLIGHT)
			continue;
		for (size_t k = 0; k < i && !found; k++)
			found = p->items[k].kind == ITEM_VEHICLE &&
				strcasecmp(p->items[k].u.v.name, it->u.f.vehicle_name) == 0;
		if (found)
			continue;
		rc = store_find_vehicle(st, it->u.f.vehicle_name, &v, &e2);
		if (rc == AD_ERR_NOTFOUND || rc == AD_ERR_ARG || rc == AD_ERR_AMBIGUOUS)
			return ad_error_set(err, AD_ERR_FORMAT, "%s:%zu: [flight]: %s; nothing imported",
					    p->path, it->line, e2.msg);
		if (rc < 0)
			return ad_error_set(err, rc, "%s", e2.msg);
	}
	return 0;
}

/* ---- writing --------------------------------------------------------- */

struct import_run {
	struct store *st;
	const struct import_plan *plan;
	const char *sha256, *kind;
	int64_t file_id;
	struct store_put_counts put;
	struct store_import_result *res;
	size_t committed;		/* items in the batches committed so far */
};

static size_t item_rows(const struct import_item *it)
{
	return 1 + (it->kind == ITEM_MOTOR ? it->u.motor.curve.n : 0);
}

static int write_vehicle(struct import_run *r, const struct import_item *it,
			 struct ad_error *err)
{
	struct store_vehicle old, v = it->u.v;
	struct ad_error e2 = AD_ERROR_INIT(ad_error_log(err));
	int rc;

	if (store_find_vehicle(r->st, v.name, &old, &e2) == 0)
		return 0;	/* kept as stored: the file does not overwrite */
	rc = store_add_vehicle(r->st, &v, &v.id, err);
	if (rc == 0)
		rc = store_set_import_file(r->st, STORE_REC_VEHICLE, v.id, r->file_id, err);
	if (rc == 0)
		r->res->vehicles_added++;
	return rc;
}

static int write_flight(struct import_run *r, const struct import_item *it,
			struct ad_error *err)
{
	struct store_flight f = it->u.f;
	struct store_vehicle v;
	int exists = 0, rc = store_find_vehicle(r->st, f.vehicle_name, &v, err);

	if (rc < 0)
		return rc;
	f.vehicle_id = v.id;
	rc = store_flight_exists(r->st, &f, &exists, err);
	if (rc == 0 && !exists) {
		rc = store_add_flight(r->st, &f, &f.id, err);
		if (rc == 0)
			rc = store_set_import_file(r->st, STORE_REC_FLIGHT, f.id, r->file_id, err);
		if (rc == 0)
			r->res->flights_added++;
	}
	return rc;
}

static int write_item(struct import_run *r, const struct import_item *it, struct ad_error *err)
{
	const struct motor_curve *c = &it->u.motor.curve;
	int rc;

	switch (it->kind) {
	case ITEM_MOTOR:
		rc = store_put_motor(r->st, &it->u.motor.m, c->n ? c : NULL, r->plan->format,
				     r->plan->path, r->sha256, r->file_id, &r->put, NULL, NULL, err);
		break;
	case ITEM_VEHICLE:
		rc = write_vehicle(r, it, err);
		break;
	default:
		rc = write_flight(r, it, err);
		break;
	}
	if (rc < 0)
		ad_error_prefix(err, "%s:%zu", r->plan->path, it->line);
	return rc;
}

/*
 * The first batch takes the import file's record: under the write lock,
 * another process may have completed the same file meanwhile, or begun
 * it (it is then resumed: every write below is find-or-add).
 */
static int claim_file(struct import_run *r, int *done, struct ad_error *err)
{
	struct store_import_file f;
	int rc = store_import_file_find(r->st, r->sha256, &f, err);

	*done = 0;
	if (rc < 0)
		return rc;
	if (rc == 1) {
		r->file_id = f.id;
		*done = f.complete != 0;
		r->res->already_imported = *done;
		r->res->resumed = !*done;
		return 0;
	}
	return store_import_file_begin(r->st, r->plan->path, r->sha256, r->kind, &r->file_id, err);
}

/* One transaction: the items from *next on, up to the batch's rows; the last one ends the import. */
static int write_batch(struct import_run *r, size_t *next, int first, int *done,
		       struct ad_error *err)
{
	const struct import_plan *p = r->plan;
	size_t rows = 0;
	int rc = store_tx_begin(r->st, err);

	if (rc < 0)
		return rc;
	if (first)
		rc = claim_file(r, done, err);
	while (rc == 0 && !*done && *next < p->n &&
	       (rows == 0 || rows + item_rows(&p->items[*next]) <= STORE_IMPORT_BATCH_ROWS)) {
		rows += item_rows(&p->items[*next]);
		rc = write_item(r, &p->items[(*next)++], err);
	}
	if (rc == 0 && !*done && *next == p->n) {
		rc = store_link_flights(r->st, &r->res->flights_linked, err);
		if (rc == 0)
			rc = store_import_file_done(r->st, r->file_id, err);
	}
	rc = store_tx_end(r->st, rc, err);
	if (rc == 0) {
		r->res->batches++;
		r->committed = *next;
	}
	return rc;
}

static int write_plan(struct import_run *r, struct ad_error *err)
{
	size_t next = 0;
	int done = 0, rc;

	for (int first = 1;; first = 0) {
		rc = write_batch(r, &next, first, &done, err);
		if (rc < 0 || done || next == r->plan->n)
			break;
		/* let a writer that waits for us in (store_core.c polls faster) */
		usleep((useconds_t)(STORE_IMPORT_PAUSE_S * 1e6));
	}
	if (rc < 0 && r->res->batches > 0)
		ad_error_prefix(err, "import of %s interrupted after %zu of %zu records (kept; "
				     "import the file again to complete it)",
				r->plan->path, r->committed, r->plan->n);
	r->res->motors_added = r->put.motors_added;
	r->res->motors_skipped = r->put.motors_existing;
	r->res->curves_added = r->put.curves_added;
	r->res->curves_skipped = r->put.curves_existing;
	return rc;
}

/* ---- the import ------------------------------------------------------ */

static int read_plan(const char *kind, const char *path, const struct store_import_options *opt,
		     struct import_plan *p, struct ad_error *err)
{
	const char *source = opt && opt->source ? opt->source : "user";
	int rc;

	p->path = path;
	if (strcmp(kind, "RASP") == 0 || strcmp(kind, "RockSim") == 0) {
		if ((rc = store_source_check(source, err)) < 0)
			return rc;
		p->format = kind;
		return import_read_motor_file(path, strcmp(kind, "RockSim") == 0, source, p, err);
	}
	if (strcmp(kind, "thrustcurve-db") == 0) {
		p->format = kind;
		return import_read_tcdb(path, p, err);
	}
	p->format = "";
	return import_read_records(path, p, err);
}

int store_import(struct store *st, const char *path, const struct store_import_options *opt,
		 struct store_import_result *res, struct ad_error *err)
{
	struct store_import_result local;
	struct store_import_file f;
	struct import_plan plan = { 0 };
	struct import_run run = { 0 };
	const char *kind;
	char sha[65];
	int rc;

	if (!res)
		res = &local;
	memset(res, 0, sizeof *res);
	if (!(kind = import_kind(path, err)))
		return err ? err->code : AD_ERR_FORMAT;
	ad_strlcpy(res->kind, kind, sizeof res->kind);
	if ((rc = store_sha256_file(path, sha, err)) < 0)
		return rc;
	rc = store_import_file_find(st, sha, &f, err);
	if (rc == 1 && f.complete) {
		res->already_imported = 1;
		return 0;
	}
	if (rc < 0 || (rc = read_plan(kind, path, opt, &plan, err)) < 0)
		goto done;
	res->curves_refused = plan.curves_refused;
	if ((rc = check_flight_vehicles(st, &plan, err)) < 0)
		goto done;
	/* an import is where a damaged file would take damage: check it first */
	if ((rc = store_quick_check(st, err)) < 0) {
		ad_error_prefix(err, "%s not imported", path);
		goto done;
	}
	run.st = st;
	run.plan = &plan;
	run.sha256 = sha;
	run.kind = kind;
	run.res = res;
	rc = write_plan(&run, err);
done:
	import_plan_free(&plan);
	return rc;
}
