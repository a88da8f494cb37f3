/*
 * store_records.c - what is the same for every record kind: removing
 * (one table of what each kind is and what depends on it), counting, and
 * the records of imported files (store_records.h, store_records_int.h).
 */
#include "analysis/db/store_records_int.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common/util.h"

/* ---- removing -------------------------------------------------------- */

/* Rows of another table that keep a record from being removed. */
struct store_dep {
	const char *table, *col, *what;
};

static const struct {
	enum store_record_kind kind;
	const char *table, *what;
	struct store_dep deps[2];
} removal[] = {
	{ STORE_REC_MOTOR, "motors", "motor",
	  { { "static_tests", "motor_id", "static test(s)" }, { "flights", "motor_id", "flight(s)" } } },
	{ STORE_REC_VEHICLE, "vehicles", "vehicle",
	  { { "flights", "vehicle_id", "flight(s)" },
	    { "balance_runs", "vehicle_id", "balance run(s)" } } },
	{ STORE_REC_FLIGHT, "flights", "flight", { { NULL, NULL, NULL } } },
	{ STORE_REC_TEST, "static_tests", "static test", { { NULL, NULL, NULL } } },
	{ STORE_REC_BALANCE, "balance_runs", "balance run", { { NULL, NULL, NULL } } },
};

/* Refuses the removal when other records depend on the record. */
static int check_deps(struct store *st, const struct store_dep *deps, const char *what,
		      int64_t id, struct ad_error *err)
{
	long long n[2] = { 0, 0 };
	int rc;

	for (int k = 0; k < 2 && deps[k].table; k++)
		if ((rc = store_row_count(st, deps[k].table, deps[k].col, id, &n[k], err)) < 0)
			return rc;
	if (n[0] || n[1])
		return ad_error_set(err, AD_ERR_ARG,
				    "%s #%lld not removed: %lld %s and %lld %s depend on it; remove "
				    "those first",
				    what, (long long)id, n[0], deps[0].what, n[1], deps[1].what);
	return 0;
}

/* A static test's curve goes with it unless another test shares it. */
static int remove_test_curve(struct store *st, int64_t curve_id, struct ad_error *err)
{
	long long others = 0;
	int rc;

	if (curve_id <= 0)
		return 0;
	if ((rc = store_row_count(st, "static_tests", "curve_id", curve_id, &others, err)) < 0)
		return rc;
	return others ? 0 : store_row_delete(st, "thrust_curves", curve_id, "curve", err);
}

int store_remove(struct store *st, enum store_record_kind kind, int64_t id,
		 struct ad_error *err)
{
	struct store_static_test t;
	size_t k = 0;
	int rc;

	while (k < AD_ARRAY_SIZE(removal) && removal[k].kind != kind)
		k++;
	if (k == AD_ARRAY_SIZE(removal))
		return ad_error_set(err, AD_ERR_ARG, "no record kind %d", (int)kind);
	if ((rc = store_tx_begin(st, err)) < 0)
		return rc;
	t.curve_id = 0;
	if (kind == STORE_REC_TEST)
		rc = store_row_get(st, &store_test_table, id, &t, err);
	if (rc == 0 && removal[k].deps[0].table)
		rc = check_deps(st, removal[k].deps, removal[k].what, id, err);
	if (rc == 0)
		rc = store_row_delete(st, removal[k].table, id, removal[k].what, err);
	if (rc == 0 && kind == STORE_REC_TEST)
		rc = remove_test_curve(st, t.curve_id, err);
	return store_tx_end(st, rc, err);
}

/* ---- counting -------------------------------------------------------- */

int store_count(struct store *st, struct store_counts *c, struct ad_error *err)
{
	static const char *const sql[] = {
		"SELECT count(*) FROM motors", "SELECT count(*) FROM thrust_curves",
		"SELECT count(*) FROM thrust_points", "SELECT count(*) FROM static_tests",
		"SELECT count(*) FROM vehicles", "SELECT count(*) FROM balance_runs",
		"SELECT count(*) FROM flights", "SELECT count(*) FROM import_files",
		"SELECT count(*) FROM import_files WHERE complete = 0",
	};
	size_t *dst[] = { &c->motors, &c->curves, &c->points, &c->static_tests, &c->vehicles,
			  &c->balance_runs, &c->flights, &c->import_files, &c->imports_incomplete };
	long long v;
	int rc;

	for (size_t i = 0; i < AD_ARRAY_SIZE(sql); i++) {
		if ((rc = store_query_int(st, sql[i], &v, err)) < 0)
			return rc;
		*dst[i] = (size_t)v;
	}
	return 0;
}

/* ---- import files ---------------------------------------------------- */

#define IC(type, flags, name, member) \
	STORE_COL(type, flags, name, NULL, store_import_file, member)

static const struct store_col import_file_cols[] = {
	IC(STORE_INT, STORE_COL_RO, "id", id),
	IC(STORE_TEXT, 0, "path", path),
	IC(STORE_TEXT, 0, "sha256", sha256),
	IC(STORE_TEXT, 0, "kind", kind),
	IC(STORE_TEXT, STORE_COL_CREATED, "imported_utc", imported_utc),
	IC(STORE_INT, 0, "complete", complete),
};

const struct store_table store_import_file_table = {
	"import_files", "i", NULL, "import file", import_file_cols,
	AD_ARRAY_SIZE(import_file_cols), sizeof(struct store_import_file), NULL,
};

int store_import_file_find(struct store *st, const char *sha256, struct store_import_file *out,
			   struct ad_error *err)
{
	struct store_arg a = STORE_ARG_T(sha256);

	return store_row_find(st, &store_import_file_table, "i.sha256 = ?1", &a, 1, out, err);
}

int store_import_file_begin(struct store *st, const char *path, const char *sha256,
			    const char *kind, int64_t *id, struct ad_error *err)
{
	struct store_import_file f;

	memset(&f, 0, sizeof f);
	ad_strlcpy(f.path, path, sizeof f.path);
	ad_strlcpy(f.sha256, sha256, sizeof f.sha256);
	ad_strlcpy(f.kind, kind, sizeof f.kind);
	f.complete = 0;
	return store_row_insert(st, &store_import_file_table, &f, id, err);
}

int store_import_file_done(struct store *st, int64_t id, struct ad_error *err)
{
	struct store_stmt *s;
	int rc = store_prepare(st, "UPDATE import_files SET complete = 1 WHERE id = ?1", &s, err);

	if (rc < 0)
		return rc;
	store_bind_int(s, 1, id);
	rc = store_step(st, s, "import file", err);
	store_release(st, s);
	return rc;
}
