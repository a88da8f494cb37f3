/*
 * store_chamber.c - static tests' chamber figures and the propellants
 * (analysis/db/store_chamber.h; the tables in docs/schema.md, created by
 * migration 5 of store_schema.c). Records like store_test.c's: the rows
 * go through the core's row mechanism (store_sql.h).
 */
#include "analysis/db/store_chamber.h"
#include "analysis/db/store_records_int.h"

#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common/util.h"

/* ---- the tables --------------------------------------------------------- */

#define CC(type, flags, name, expr, member) \
	STORE_COL(type, flags, name, expr, store_test_chamber, member)

static const struct store_col chamber_cols[] = {
	CC(STORE_INT, 0, "test_id", NULL, test_id),
	CC(STORE_TEXT, 0, "pressure_column", NULL, pressure_column),
	CC(STORE_TEXT, 0, "pressure_reference", NULL, pressure_reference),
	CC(STORE_REAL, 0, "ambient_pa", NULL, ambient_pa),
	CC(STORE_REAL, 0, "throat_mm", NULL, throat_mm),
	CC(STORE_REAL, 0, "exit_mm", NULL, exit_mm),
	CC(STORE_TEXT, 0, "grain", NULL, grain),
	CC(STORE_REAL, 0, "prop_mass_kg", NULL, prop_mass_kg),
	CC(STORE_REAL, 0, "peak_pressure_pa", NULL, peak_pressure_pa),
	CC(STORE_REAL, 0, "average_pressure_pa", NULL, average_pressure_pa),
	CC(STORE_REAL, 0, "pressure_impulse_pa_s", NULL, pressure_impulse_pa_s),
	CC(STORE_REAL, 0, "action_time_s", NULL, action_time_s),
	CC(STORE_REAL, 0, "cstar_mps", NULL, cstar_mps),
	CC(STORE_REAL, 0, "thrust_coefficient", NULL, thrust_coefficient),
	CC(STORE_REAL, 0, "kn_initial", NULL, kn_initial),
	CC(STORE_REAL, 0, "kn_peak", NULL, kn_peak),
	/* from the static test and its motor */
	CC(STORE_TEXT, STORE_COL_RO, "", "t.run_path", run_path),
	CC(STORE_TEXT, STORE_COL_RO, "", "t.run_sha256", run_sha256),
	CC(STORE_TEXT, STORE_COL_RO, "", "m.manufacturer || ' ' || m.designation", motor_name),
};

static void chamber_init(void *rec)
{
	store_test_chamber_init(rec);
}

static const struct store_table chamber_table = {
	"static_test_chambers", "c",
	"static_test_chambers c JOIN static_tests t ON t.id = c.test_id"
	" JOIN motors m ON m.id = t.motor_id",
	"static test's chamber figures", chamber_cols, AD_ARRAY_SIZE(chamber_cols),
	sizeof(struct store_test_chamber), chamber_init,
};

#define PC(type, flags, name, member) STORE_COL(type, flags, name, NULL, store_propellant, member)

static const struct store_col propellant_cols[] = {
	PC(STORE_INT, STORE_COL_RO, "id", id),
	PC(STORE_TEXT, 0, "name", name),
	PC(STORE_REAL, 0, "a", a),
	PC(STORE_REAL, 0, "n", n),
	PC(STORE_REAL, 0, "a_stderr", a_stderr),
	PC(STORE_REAL, 0, "n_stderr", n_stderr),
	PC(STORE_REAL, 0, "cov_ln_a_n", cov_ln_a_n),
	PC(STORE_REAL, 0, "p_min_pa", p_min_pa),
	PC(STORE_REAL, 0, "p_max_pa", p_max_pa),
	PC(STORE_REAL, 0, "density_kg_m3", density_kg_m3),
	PC(STORE_REAL, 0, "cstar_mps", cstar_mps),
	PC(STORE_TEXT, 0, "sources", sources),
	PC(STORE_TEXT, 0, "command", command),
	PC(STORE_TEXT, STORE_COL_CREATED, "created_utc", created_utc),
};

static const struct store_table propellant_table = {
	"propellants", "p", NULL, "propellant", propellant_cols, AD_ARRAY_SIZE(propellant_cols),
	sizeof(struct store_propellant), NULL,
};

/* ---- static tests' chambers --------------------------------------------- */

void store_test_chamber_init(struct store_test_chamber *c)
{
	memset(c, 0, sizeof(*c));
	ad_strlcpy(c->pressure_reference, "gauge", sizeof(c->pressure_reference));
	c->ambient_pa = c->throat_mm = c->exit_mm = c->prop_mass_kg = NAN;
	c->peak_pressure_pa = c->average_pressure_pa = c->pressure_impulse_pa_s = NAN;
	c->action_time_s = c->cstar_mps = c->thrust_coefficient = NAN;
	c->kn_initial = c->kn_peak = NAN;
}

static int insert_chamber(struct store *st, int64_t test_id, const struct store_test_chamber *c,
			  struct ad_error *err)
{
	struct store_test_chamber row = *c;

	if (strcmp(c->pressure_reference, "gauge") != 0 && strcmp(c->pressure_reference, "absolute") != 0)
		return ad_error_set(err, AD_ERR_ARG, "pressure reference '%s': expected gauge or absolute",
				    c->pressure_reference);
	row.test_id = test_id;
	return store_row_insert(st, &chamber_table, &row, NULL, err);
}

int store_add_chamber_test(struct store *st, const char *motor_name,
			   const struct motor_curve *curve, const struct thrust_result *r,
			   const struct store_provenance *p, const struct store_test_chamber *c,
			   int64_t *test_id, struct ad_error *err)
{
	int64_t id = 0;
	int rc;

	if ((rc = store_tx_begin(st, err)) < 0)
		return rc;
	rc = store_add_static_test(st, motor_name, curve, r, p, &id, err);
	if (rc == 0 && c)
		rc = insert_chamber(st, id, c, err);
	rc = store_tx_end(st, rc, err);
	if (rc == 0 && test_id)
		*test_id = id;
	return rc;
}

int store_get_test_chamber(struct store *st, int64_t id, struct store_test_chamber *out,
			   struct ad_error *err)
{
	struct store_arg a = STORE_ARG_I(id);
	struct store_test_chamber *rows = NULL;
	struct store_static_test t;
	size_t n = 0;
	int rc;

	store_test_chamber_init(out);
	/* ordered by the key: the table has no id column for the default order */
	if ((rc = store_row_list(st, &chamber_table, "c.test_id = ?1", "c.test_id", &a, 1,
				 (void **)&rows, &n, err)) < 0)
		return rc;
	if (n == 1)
		*out = rows[0];
	free(rows);
	if (n == 1)
		return 0;
	/* none: say whether the test is missing or was stored without a chamber */
	if ((rc = store_get_static_test(st, id, &t, err)) < 0)
		return rc;
	return ad_error_set(err, AD_ERR_NOTFOUND,
			    "static test #%lld has no chamber figures (stored by thrust --store "
			    "without a pressure channel)", (long long)id);
}

/* ---- propellants ---------------------------------------------------------- */

static int name_check(const char *name, struct ad_error *err)
{
	size_t n = name ? strlen(name) : 0;

	if (n == 0 || n >= sizeof(((struct store_propellant *)0)->name))
		return ad_error_set(err, AD_ERR_ARG, "propellant name: 1 to %zu characters, got %zu",
				    sizeof(((struct store_propellant *)0)->name) - 1, n);
	for (const char *c = name; *c; c++)
		if (!isalnum((unsigned char)*c) && !strchr(" -_.+()/", *c))
			return ad_error_set(err, AD_ERR_ARG,
					    "propellant name '%s': use letters, digits, blanks and - _ . + ( ) /",
					    name);
	return 0;
}

static int law_check(const struct store_propellant *p, struct ad_error *err)
{
	if (!(p->a > 0) || !isfinite(p->a) || !(p->n > -1 && p->n < 1))
		return ad_error_set(err, AD_ERR_RANGE, "propellant '%s': a = %g, n = %g is not a burn-rate law",
				    p->name, p->a, p->n);
	if (!(p->p_min_pa >= 0) || !(p->p_max_pa >= p->p_min_pa) || !isfinite(p->p_max_pa))
		return ad_error_set(err, AD_ERR_RANGE, "propellant '%s': pressure range %g .. %g Pa",
				    p->name, p->p_min_pa, p->p_max_pa);
	if (p->n_tests > STORE_PROPELLANT_MAX_TESTS)
		return ad_error_set(err, AD_ERR_RANGE, "propellant '%s': more than %d tests", p->name,
				    STORE_PROPELLANT_MAX_TESTS);
	return 0;
}

/* The propellant named so (case-insensitive: the column's collation): 1 found, 0 none. */
static int find_row(struct store *st, const char *name, struct store_propellant *out,
		    struct ad_error *err)
{
	struct store_arg a = STORE_ARG_T(name);

	return store_row_find(st, &propellant_table, "p.name = ?1", &a, 1, out, err);
}

static int link_tests(struct store *st, const struct store_propellant *p, int64_t id,
		      struct ad_error *err)
{
	struct store_stmt *s;
	int rc = 0;

	if (p->n_tests == 0)
		return 0;
	if ((rc = store_prepare(st, "INSERT OR IGNORE INTO propellant_tests VALUES (?1, ?2)", &s,
				err)) < 0)
		return rc;
	for (size_t i = 0; i < p->n_tests && rc >= 0; i++) {
		store_reset(s);
		store_bind_int(s, 1, id);
		store_bind_int(s, 2, p->test_ids[i]);
		rc = store_step(st, s, "a propellant's test", err);
	}
	store_release(st, s);
	return rc < 0 ? rc : 0;
}

int store_put_propellant(struct store *st, const struct store_propellant *p, int replace,
			 int64_t *id, struct ad_error *err)
{
	struct store_propellant old;
	int64_t nid = 0;
	int rc, found;

	if ((rc = name_check(p->name, err)) < 0 || (rc = law_check(p, err)) < 0)
		return rc;
	if ((rc = store_tx_begin(st, err)) < 0)
		return rc;
	rc = found = find_row(st, p->name, &old, err);
	if (rc > 0)
		rc = 0;
	if (rc == 0 && found && !replace)
		rc = ad_error_set(err, AD_ERR_ARG, "propellant '%s' exists (#%lld); --force replaces it",
				  p->name, (long long)old.id);
	/* its links to tests go with it (ON DELETE CASCADE) */
	if (rc == 0 && found)
		rc = store_row_delete(st, propellant_table.name, old.id, propellant_table.what, err);
	if (rc == 0)
		rc = store_row_insert(st, &propellant_table, p, &nid, err);
	if (rc == 0)
		rc = link_tests(st, p, nid, err);
	rc = store_tx_end(st, rc, err);
	if (rc == 0 && id)
		*id = nid;
	return rc;
}

int store_find_propellant(struct store *st, const char *name, struct store_propellant *out,
			  struct ad_error *err)
{
	struct store_stmt *s;
	int rc;

	memset(out, 0, sizeof(*out));
	if ((rc = find_row(st, name, out, err)) < 0)
		return rc;
	if (rc == 0)
		return ad_error_set(err, AD_ERR_NOTFOUND, "no propellant '%s' in %s", name,
				    store_path(st));
	out->n_tests = 0;
	if ((rc = store_prepare(st, "SELECT test_id FROM propellant_tests WHERE propellant_id = ?1"
				    " ORDER BY test_id", &s, err)) < 0)
		return rc;
	store_bind_int(s, 1, out->id);
	while ((rc = store_step(st, s, "a propellant's tests", err)) == 1 &&
	       out->n_tests < STORE_PROPELLANT_MAX_TESTS)
		out->test_ids[out->n_tests++] = store_col_int(s, 0);
	store_release(st, s);
	return rc < 0 ? rc : 0;
}
