/*
 * store_chamber.c - static tests' chamber figures and the propellants
 * (analysis/db/store_chamber.h; the tables in docs/schema.md). Its
 * tables are migration 4 of store.c, whose SQL is here.
 */
#include "analysis/db/store_chamber.h"
#include "analysis/db/store_int.h"

#include <ctype.h>
#include <math.h>
#include <sqlite3.h>
#include <stdio.h>
#include <string.h>

#include "common/util.h"

const char store_chamber_schema_sql[] =
	"CREATE TABLE static_test_chambers ("
	" test_id INTEGER PRIMARY KEY REFERENCES static_tests(id) ON DELETE CASCADE,"
	" pressure_column TEXT NOT NULL DEFAULT '',"
	" pressure_reference TEXT NOT NULL CHECK (pressure_reference IN ('gauge', 'absolute')),"
	" ambient_pa REAL, throat_mm REAL, exit_mm REAL, grain TEXT NOT NULL DEFAULT '',"
	" prop_mass_kg REAL, peak_pressure_pa REAL, average_pressure_pa REAL,"
	" pressure_impulse_pa_s REAL, action_time_s REAL, cstar_mps REAL,"
	" thrust_coefficient REAL, kn_initial REAL, kn_peak REAL) STRICT;"
	"CREATE TABLE propellants ("
	" id INTEGER PRIMARY KEY, name TEXT NOT NULL UNIQUE COLLATE NOCASE,"
	" a REAL NOT NULL CHECK (a > 0), n REAL NOT NULL CHECK (n > -1 AND n < 1),"
	" a_stderr REAL, n_stderr REAL, cov_ln_a_n REAL,"
	" p_min_pa REAL NOT NULL, p_max_pa REAL NOT NULL CHECK (p_max_pa >= p_min_pa),"
	" density_kg_m3 REAL, cstar_mps REAL, sources TEXT NOT NULL DEFAULT '',"
	" command TEXT NOT NULL DEFAULT '', created_utc TEXT NOT NULL) STRICT;"
	"CREATE TABLE propellant_tests ("
	" propellant_id INTEGER NOT NULL REFERENCES propellants(id) ON DELETE CASCADE,"
	" test_id INTEGER NOT NULL REFERENCES static_tests(id) ON DELETE CASCADE,"
	" PRIMARY KEY (propellant_id, test_id)) STRICT, WITHOUT ROWID;"
	"CREATE INDEX propellant_tests_test ON propellant_tests(test_id);";

static int db_fail(struct store *st, struct ad_error *err, const char *what)
{
	return ad_error_set(err, AD_ERR_DB, "%s: %s: %s", store_path(st), what,
			    sqlite3_errmsg(store_sqlite(st)));
}

static int prep(struct store *st, const char *sql, sqlite3_stmt **s, struct ad_error *err)
{
	if (sqlite3_prepare_v2(store_sqlite(st), sql, -1, s, NULL) != SQLITE_OK)
		return db_fail(st, err, "prepare");
	return 0;
}

/* A REAL that is not known is NULL. */
static void bind_real(sqlite3_stmt *s, int i, double v)
{
	if (isfinite(v))
		sqlite3_bind_double(s, i, v);
	else
		sqlite3_bind_null(s, i);
}

static void bind_text(sqlite3_stmt *s, int i, const char *v)
{
	sqlite3_bind_text(s, i, v ? v : "", -1, SQLITE_TRANSIENT);
}

static double col_real(sqlite3_stmt *s, int i)
{
	return sqlite3_column_type(s, i) == SQLITE_NULL ? NAN : sqlite3_column_double(s, i);
}

static void col_text(sqlite3_stmt *s, int i, char *buf, size_t size)
{
	const unsigned char *t = sqlite3_column_text(s, i);
	ad_strlcpy(buf, t ? (const char *)t : "", size);
}

static int step_done(struct store *st, sqlite3_stmt *s, struct ad_error *err, const char *what)
{
	int rc = sqlite3_step(s) == SQLITE_DONE ? 0 : db_fail(st, err, what);

	sqlite3_finalize(s);
	return rc;
}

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
	static const char sql[] =
		"INSERT INTO static_test_chambers (test_id, pressure_column, pressure_reference,"
		" ambient_pa, throat_mm, exit_mm, grain, prop_mass_kg, peak_pressure_pa,"
		" average_pressure_pa, pressure_impulse_pa_s, action_time_s, cstar_mps,"
		" thrust_coefficient, kn_initial, kn_peak) VALUES"
		" (?1,?2,?3,?4,?5,?6,?7,?8,?9,?10,?11,?12,?13,?14,?15,?16)";
	const double v[] = { c->ambient_pa, c->throat_mm, c->exit_mm };
	const double w[] = { c->prop_mass_kg, c->peak_pressure_pa, c->average_pressure_pa,
			     c->pressure_impulse_pa_s, c->action_time_s, c->cstar_mps,
			     c->thrust_coefficient, c->kn_initial, c->kn_peak };
	sqlite3_stmt *s;
	int rc;

	if (strcmp(c->pressure_reference, "gauge") != 0 && strcmp(c->pressure_reference, "absolute") != 0)
		return ad_error_set(err, AD_ERR_ARG, "pressure reference '%s': expected gauge or absolute",
				    c->pressure_reference);
	if ((rc = prep(st, sql, &s, err)) < 0)
		return rc;
	sqlite3_bind_int64(s, 1, test_id);
	bind_text(s, 2, c->pressure_column);
	bind_text(s, 3, c->pressure_reference);
	for (int i = 0; i < 3; i++)
		bind_real(s, 4 + i, v[i]);
	bind_text(s, 7, c->grain);
	for (int i = 0; i < 9; i++)
		bind_real(s, 8 + i, w[i]);
	return step_done(st, s, err, "add a static test's chamber figures");
}

int store_add_chamber_test(struct store *st, const char *motor_name,
			   const struct motor_curve *curve, const struct thrust_result *r,
			   const struct thrust_options *o, const struct store_provenance *p,
			   const struct store_test_chamber *c, int64_t *test_id,
			   struct ad_error *err)
{
	int64_t id = 0;
	int rc;

	if ((rc = store_tx_begin(st, err)) < 0)
		return rc;
	rc = store_add_static_test(st, motor_name, curve, r, o, p, &id, err);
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
	static const char sql[] =
		"SELECT c.pressure_column, c.pressure_reference, c.ambient_pa, c.throat_mm,"
		" c.exit_mm, c.grain, c.prop_mass_kg, c.peak_pressure_pa, c.average_pressure_pa,"
		" c.pressure_impulse_pa_s, c.action_time_s, c.cstar_mps, c.thrust_coefficient,"
		" c.kn_initial, c.kn_peak, t.run_path, t.run_sha256,"
		" m.manufacturer || ' ' || m.designation, c.test_id"
		" FROM static_tests t JOIN motors m ON m.id = t.motor_id"
		" LEFT JOIN static_test_chambers c ON c.test_id = t.id WHERE t.id = ?1";
	double *reals[] = { &out->ambient_pa, &out->throat_mm, &out->exit_mm };
	double *more[] = { &out->prop_mass_kg, &out->peak_pressure_pa, &out->average_pressure_pa,
			   &out->pressure_impulse_pa_s, &out->action_time_s, &out->cstar_mps,
			   &out->thrust_coefficient, &out->kn_initial, &out->kn_peak };
	sqlite3_stmt *s;
	int rc;

	store_test_chamber_init(out);
	if ((rc = prep(st, sql, &s, err)) < 0)
		return rc;
	sqlite3_bind_int64(s, 1, id);
	rc = sqlite3_step(s);
	if (rc != SQLITE_ROW) {
		sqlite3_finalize(s);
		if (rc != SQLITE_DONE)
			return db_fail(st, err, "static test");
		return ad_error_set(err, AD_ERR_NOTFOUND, "%s: no static test #%lld", store_path(st),
				    (long long)id);
	}
	if (sqlite3_column_type(s, 18) == SQLITE_NULL) {
		sqlite3_finalize(s);
		return ad_error_set(err, AD_ERR_NOTFOUND,
				    "static test #%lld has no chamber figures (stored by thrust --store "
				    "without a pressure channel)", (long long)id);
	}
	out->test_id = id;
	col_text(s, 0, out->pressure_column, sizeof(out->pressure_column));
	col_text(s, 1, out->pressure_reference, sizeof(out->pressure_reference));
	for (int i = 0; i < 3; i++)
		*reals[i] = col_real(s, 2 + i);
	col_text(s, 5, out->grain, sizeof(out->grain));
	for (int i = 0; i < 9; i++)
		*more[i] = col_real(s, 6 + i);
	col_text(s, 15, out->run_path, sizeof(out->run_path));
	col_text(s, 16, out->run_sha256, sizeof(out->run_sha256));
	col_text(s, 17, out->motor_name, sizeof(out->motor_name));
	sqlite3_finalize(s);
	return 0;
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

/* The id of the propellant named so, 0 when none. */
static int find_id(struct store *st, const char *name, int64_t *id, struct ad_error *err)
{
	sqlite3_stmt *s;
	int rc;

	*id = 0;
	if ((rc = prep(st, "SELECT id FROM propellants WHERE name = ?1", &s, err)) < 0)
		return rc;
	bind_text(s, 1, name);
	rc = sqlite3_step(s);
	if (rc == SQLITE_ROW)
		*id = sqlite3_column_int64(s, 0);
	sqlite3_finalize(s);
	return rc == SQLITE_ROW || rc == SQLITE_DONE ? 0 : db_fail(st, err, "propellant");
}

static int insert_propellant(struct store *st, const struct store_propellant *p, int64_t *id,
			     struct ad_error *err)
{
	static const char sql[] =
		"INSERT INTO propellants (name, a, n, a_stderr, n_stderr, cov_ln_a_n, p_min_pa,"
		" p_max_pa, density_kg_m3, cstar_mps, sources, command, created_utc)"
		" VALUES (?1,?2,?3,?4,?5,?6,?7,?8,?9,?10,?11,?12,?13)";
	const double v[] = { p->a, p->n, p->a_stderr, p->n_stderr, p->cov_ln_a_n, p->p_min_pa,
			     p->p_max_pa, p->density_kg_m3, p->cstar_mps };
	char now[40];
	sqlite3_stmt *s;
	int rc;

	if ((rc = prep(st, sql, &s, err)) < 0)
		return rc;
	ad_utc_iso8601(now, sizeof(now));
	bind_text(s, 1, p->name);
	for (int i = 0; i < 9; i++)
		bind_real(s, 2 + i, v[i]);
	bind_text(s, 11, p->sources);
	bind_text(s, 12, p->command);
	bind_text(s, 13, now);
	if ((rc = step_done(st, s, err, "add propellant")) < 0)
		return rc;
	*id = sqlite3_last_insert_rowid(store_sqlite(st));
	for (size_t i = 0; i < p->n_tests && rc == 0; i++) {
		if ((rc = prep(st, "INSERT OR IGNORE INTO propellant_tests VALUES (?1, ?2)", &s, err)) < 0)
			break;
		sqlite3_bind_int64(s, 1, *id);
		sqlite3_bind_int64(s, 2, p->test_ids[i]);
		rc = step_done(st, s, err, "link a propellant to its test");
	}
	return rc;
}

int store_put_propellant(struct store *st, const struct store_propellant *p, int replace,
			 int64_t *id, struct ad_error *err)
{
	int64_t old = 0, nid = 0;
	int rc;

	if ((rc = name_check(p->name, err)) < 0 || (rc = law_check(p, err)) < 0)
		return rc;
	if ((rc = store_tx_begin(st, err)) < 0)
		return rc;
	rc = find_id(st, p->name, &old, err);
	if (rc == 0 && old && !replace)
		rc = ad_error_set(err, AD_ERR_ARG, "propellant '%s' exists (#%lld); --force replaces it",
				  p->name, (long long)old);
	if (rc == 0 && old) {
		sqlite3_stmt *s;
		if ((rc = prep(st, "DELETE FROM propellants WHERE id = ?1", &s, err)) == 0) {
			sqlite3_bind_int64(s, 1, old);
			rc = step_done(st, s, err, "replace propellant");
		}
	}
	if (rc == 0)
		rc = insert_propellant(st, p, &nid, err);
	rc = store_tx_end(st, rc, err);
	if (rc == 0 && id)
		*id = nid;
	return rc;
}

int store_find_propellant(struct store *st, const char *name, struct store_propellant *out,
			  struct ad_error *err)
{
	static const char sql[] =
		"SELECT id, name, a, n, a_stderr, n_stderr, cov_ln_a_n, p_min_pa, p_max_pa,"
		" density_kg_m3, cstar_mps, sources, command, created_utc FROM propellants"
		" WHERE name = ?1";
	double *v[] = { &out->a, &out->n, &out->a_stderr, &out->n_stderr, &out->cov_ln_a_n,
			&out->p_min_pa, &out->p_max_pa, &out->density_kg_m3, &out->cstar_mps };
	sqlite3_stmt *s;
	int rc;

	memset(out, 0, sizeof(*out));
	if ((rc = prep(st, sql, &s, err)) < 0)
		return rc;
	bind_text(s, 1, name);
	rc = sqlite3_step(s);
	if (rc != SQLITE_ROW) {
		sqlite3_finalize(s);
		return rc == SQLITE_DONE ? ad_error_set(err, AD_ERR_NOTFOUND, "no propellant '%s' in %s",
							name, store_path(st))
					 : db_fail(st, err, "propellant");
	}
	out->id = sqlite3_column_int64(s, 0);
	col_text(s, 1, out->name, sizeof(out->name));
	for (int i = 0; i < 9; i++)
		*v[i] = col_real(s, 2 + i);
	col_text(s, 11, out->sources, sizeof(out->sources));
	col_text(s, 12, out->command, sizeof(out->command));
	col_text(s, 13, out->created_utc, sizeof(out->created_utc));
	sqlite3_finalize(s);
	if ((rc = prep(st, "SELECT test_id FROM propellant_tests WHERE propellant_id = ?1"
			   " ORDER BY test_id", &s, err)) < 0)
		return rc;
	sqlite3_bind_int64(s, 1, out->id);
	while ((rc = sqlite3_step(s)) == SQLITE_ROW && out->n_tests < STORE_PROPELLANT_MAX_TESTS)
		out->test_ids[out->n_tests++] = sqlite3_column_int64(s, 0);
	sqlite3_finalize(s);
	return rc == SQLITE_ROW || rc == SQLITE_DONE ? 0 : db_fail(st, err, "propellant tests");
}
