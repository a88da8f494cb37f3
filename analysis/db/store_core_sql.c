/*
 * store_core_sql.c - the core's statements and its one mechanism for the
 * rows of every record type (store_sql.h): a record type is a table of
 * its columns (name, type, member), and reading, inserting, updating,
 * listing and deleting are written once over that table.
 */
#include "analysis/db/store_core_int.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common/util.h"

/* Longest statement the row mechanism builds (the widest table's columns). */
#define STORE_SQL_MAX 4096

/* ---- statements ------------------------------------------------------ */

static sqlite3_stmt *raw(struct store_stmt *s)
{
	return (sqlite3_stmt *)s;
}

/*
 * From the connection's cache; a statement is handed out once at a time
 * (a nested use of the same SQL gets a fresh one, finalized on release),
 * and one in use is never evicted.
 */
int store_prepare(struct store *st, const char *sql, struct store_stmt **out,
		  struct ad_error *err)
{
	sqlite3_stmt *s;
	unsigned slot = STORE_STMT_CACHE;

	for (unsigned i = 0; i < STORE_STMT_CACHE; i++)
		if (st->cache[i].sql && !st->cache[i].busy && strcmp(st->cache[i].sql, sql) == 0) {
			st->cache[i].busy = 1;
			*out = (struct store_stmt *)st->cache[i].stmt;
			return 0;
		}
	if (sqlite3_prepare_v3(st->db, sql, -1, SQLITE_PREPARE_PERSISTENT, &s, NULL) != SQLITE_OK)
		return store_db_fail(st, err, "prepare");
	for (unsigned k = 0; k < STORE_STMT_CACHE && slot == STORE_STMT_CACHE; k++) {
		unsigned i = (st->cache_next + k) % STORE_STMT_CACHE;
		if (!st->cache[i].busy)
			slot = i;
	}
	if (slot < STORE_STMT_CACHE) {
		char *copy = ad_strdup(sql);
		if (copy) {
			if (st->cache[slot].stmt)
				sqlite3_finalize(st->cache[slot].stmt);
			free(st->cache[slot].sql);
			st->cache[slot].sql = copy;
			st->cache[slot].stmt = s;
			st->cache[slot].busy = 1;
			st->cache_next = slot + 1;
		}
	}
	*out = (struct store_stmt *)s;
	return 0;
}

void store_release(struct store *st, struct store_stmt *s)
{
	if (!s)
		return;
	for (unsigned i = 0; i < STORE_STMT_CACHE; i++)
		if (st->cache[i].stmt == raw(s)) {
			sqlite3_reset(raw(s));
			sqlite3_clear_bindings(raw(s));
			st->cache[i].busy = 0;
			return;
		}
	sqlite3_finalize(raw(s));	/* not cached */
}

void store_reset(struct store_stmt *s)
{
	sqlite3_reset(raw(s));
	sqlite3_clear_bindings(raw(s));
}

void store_bind_text(struct store_stmt *s, int i, const char *v)
{
	sqlite3_bind_text(raw(s), i, v ? v : "", -1, SQLITE_TRANSIENT);
}

/* Unknown numbers are NULL in the database, NAN in the structs. */
void store_bind_real(struct store_stmt *s, int i, double v)
{
	if (isfinite(v))
		sqlite3_bind_double(raw(s), i, v);
	else
		sqlite3_bind_null(raw(s), i);
}

void store_bind_int(struct store_stmt *s, int i, int64_t v)
{
	sqlite3_bind_int64(raw(s), i, v);
}

void store_bind_id(struct store_stmt *s, int i, int64_t id)
{
	if (id > 0)
		sqlite3_bind_int64(raw(s), i, id);
	else
		sqlite3_bind_null(raw(s), i);
}

void store_bind_null(struct store_stmt *s, int i)
{
	sqlite3_bind_null(raw(s), i);
}

int store_step(struct store *st, struct store_stmt *s, const char *what,
	       struct ad_error *err)
{
	int rc = sqlite3_step(raw(s));

	if (rc == SQLITE_ROW)
		return 1;
	if (rc == SQLITE_DONE)
		return 0;
	if (rc == SQLITE_CONSTRAINT_UNIQUE || rc == SQLITE_CONSTRAINT_PRIMARYKEY)
		return ad_error_set(err, AD_ERR_ARG, "%s: already exists", what);
	if (rc == SQLITE_CONSTRAINT_FOREIGNKEY)
		return ad_error_set(err, AD_ERR_NOTFOUND, "%s: refers to a record that does not exist",
				    what);
	return store_db_fail(st, err, what);
}

double store_col_real(struct store_stmt *s, int i)
{
	return sqlite3_column_type(raw(s), i) == SQLITE_NULL ? NAN
							      : sqlite3_column_double(raw(s), i);
}

int64_t store_col_int(struct store_stmt *s, int i)
{
	return sqlite3_column_int64(raw(s), i);
}

void store_col_text(struct store_stmt *s, int i, char *buf, size_t size)
{
	const unsigned char *t = sqlite3_column_text(raw(s), i);

	ad_strlcpy(buf, t ? (const char *)t : "", size);
}

int64_t store_last_id(struct store *st)
{
	return sqlite3_last_insert_rowid(st->db);
}

int store_changes(struct store *st)
{
	return sqlite3_changes(st->db);
}

int store_exec(struct store *st, const char *sql, struct ad_error *err)
{
	char *msg = NULL;
	int rc;

	if (sqlite3_exec(st->db, sql, NULL, NULL, &msg) == SQLITE_OK)
		return 0;
	sqlite3_free(msg);
	rc = store_db_fail(st, err, "SQL");
	return rc;
}

int store_query_int(struct store *st, const char *sql, long long *v, struct ad_error *err)
{
	struct store_stmt *s;
	int rc = store_prepare(st, sql, &s, err);

	if (rc < 0)
		return rc;
	rc = store_step(st, s, "query", err);
	*v = rc == 1 ? sqlite3_column_int64(raw(s), 0) : 0;
	store_release(st, s);
	return rc < 0 ? rc : 0;
}

void store_now_utc(char *buf, size_t size)
{
	ad_utc_iso8601(buf, size);
}

/* ---- rows ------------------------------------------------------------ */

static void *member(const void *rec, const struct store_col *c)
{
	return (char *)rec + c->offset;
}

/* Appends printf-style text to a statement being built. */
__attribute__((format(printf, 3, 4))) static void sql_add(char *sql, size_t *len,
							   const char *fmt, ...)
{
	va_list ap;
	int n;

	if (*len >= STORE_SQL_MAX)
		return;
	va_start(ap, fmt);
	n = vsnprintf(sql + *len, STORE_SQL_MAX - *len, fmt, ap);
	va_end(ap);
	*len += n > 0 ? (size_t)n : 0;
}

static int sql_done(const char *what, size_t len, struct ad_error *err)
{
	if (len >= STORE_SQL_MAX)
		return ad_error_set(err, AD_ERR_ARG, "%s: statement longer than %d bytes", what,
				    STORE_SQL_MAX);
	return 0;
}

/* Whether an insert (update 0) or an update (1) writes column c. */
static int written(const struct store_col *c, int update)
{
	if (c->flags & STORE_COL_RO)
		return 0;
	if (update && (c->flags & (STORE_COL_CREATED | STORE_COL_NOUPDATE)))
		return 0;
	return 1;
}

/* Binds every written column of rec from parameter 1 on; returns the next index. */
static int bind_row(struct store_stmt *s, const struct store_table *t, const void *rec,
		    int update)
{
	char now[40];
	int k = 1;

	store_now_utc(now, sizeof now);
	for (size_t i = 0; i < t->n_cols; i++) {
		const struct store_col *c = &t->cols[i];
		const void *m = member(rec, c);
		if (!written(c, update))
			continue;
		if (c->flags & (STORE_COL_CREATED | STORE_COL_UPDATED)) {
			store_bind_text(s, k++, now);
			continue;
		}
		switch (c->type) {
		case STORE_TEXT: store_bind_text(s, k, m); break;
		case STORE_TEXT_PTR: store_bind_text(s, k, *(const char *const *)m); break;
		case STORE_REAL: store_bind_real(s, k, *(const double *)m); break;
		case STORE_INT: store_bind_int(s, k, *(const int64_t *)m); break;
		case STORE_ID: store_bind_id(s, k, *(const int64_t *)m); break;
		case STORE_SIZE: store_bind_int(s, k, (int64_t)*(const size_t *)m); break;
		}
		k++;
	}
	return k;
}

/* Reads the selected columns (every column but STORE_TEXT_PTR) into rec. */
static void read_row(struct store_stmt *s, const struct store_table *t, void *rec)
{
	int k = 0;

	if (t->init)
		t->init(rec);
	else
		memset(rec, 0, t->size);
	for (size_t i = 0; i < t->n_cols; i++) {
		const struct store_col *c = &t->cols[i];
		void *m = member(rec, c);
		switch (c->type) {
		case STORE_TEXT: store_col_text(s, k, m, c->size); break;
		case STORE_TEXT_PTR: continue;	/* not selected */
		case STORE_REAL: *(double *)m = store_col_real(s, k); break;
		case STORE_INT:
		case STORE_ID: *(int64_t *)m = store_col_int(s, k); break;
		case STORE_SIZE: *(size_t *)m = (size_t)store_col_int(s, k); break;
		}
		k++;
	}
}

int store_row_insert(struct store *st, const struct store_table *t, const void *rec,
		     int64_t *id, struct ad_error *err)
{
	char sql[STORE_SQL_MAX];
	size_t len = 0;
	struct store_stmt *s;
	int n = 0, rc;

	sql_add(sql, &len, "INSERT INTO %s (", t->name);
	for (size_t i = 0; i < t->n_cols; i++)
		if (written(&t->cols[i], 0))
			sql_add(sql, &len, "%s%s", n++ ? ", " : "", t->cols[i].name);
	sql_add(sql, &len, ") VALUES (");
	for (int i = 1; i <= n; i++)
		sql_add(sql, &len, "%s?%d", i > 1 ? ", " : "", i);
	sql_add(sql, &len, ")");
	if ((rc = sql_done(t->name, len, err)) < 0 || (rc = store_prepare(st, sql, &s, err)) < 0)
		return rc;
	bind_row(s, t, rec, 0);
	rc = store_step(st, s, t->what, err);
	store_release(st, s);
	if (rc == 0 && id)
		*id = store_last_id(st);
	return rc < 0 ? rc : 0;
}

int store_row_update(struct store *st, const struct store_table *t, const void *rec,
		     int64_t id, struct ad_error *err)
{
	char sql[STORE_SQL_MAX];
	size_t len = 0;
	struct store_stmt *s;
	int n = 0, rc, k;

	sql_add(sql, &len, "UPDATE %s SET ", t->name);
	for (size_t i = 0; i < t->n_cols; i++)
		if (written(&t->cols[i], 1)) {
			n++;
			sql_add(sql, &len, "%s%s = ?%d", n > 1 ? ", " : "", t->cols[i].name, n);
		}
	sql_add(sql, &len, " WHERE id = ?%d", n + 1);
	if ((rc = sql_done(t->name, len, err)) < 0 || (rc = store_prepare(st, sql, &s, err)) < 0)
		return rc;
	k = bind_row(s, t, rec, 1);
	store_bind_int(s, k, id);
	rc = store_step(st, s, t->what, err);
	store_release(st, s);
	if (rc == 0 && store_changes(st) != 1)
		rc = ad_error_set(err, AD_ERR_NOTFOUND, "no %s #%lld", t->what, (long long)id);
	return rc < 0 ? rc : 0;
}

/* SELECT of t's columns WHERE ... ORDER BY ... [LIMIT 1], prepared and bound. */
static int select_rows(struct store *st, const struct store_table *t, const char *where,
		       const char *order, const struct store_arg *args, size_t n_args, int one,
		       struct store_stmt **out, struct ad_error *err)
{
	char sql[STORE_SQL_MAX];
	size_t len = 0;
	int n = 0, rc;

	sql_add(sql, &len, "SELECT ");
	for (size_t i = 0; i < t->n_cols; i++) {
		const struct store_col *c = &t->cols[i];
		if (c->type == STORE_TEXT_PTR)
			continue;
		if (c->expr)
			sql_add(sql, &len, "%s%s", n++ ? ", " : "", c->expr);
		else
			sql_add(sql, &len, "%s%s.%s", n++ ? ", " : "", t->alias, c->name);
	}
	if (t->from)
		sql_add(sql, &len, " FROM %s", t->from);
	else
		sql_add(sql, &len, " FROM %s %s", t->name, t->alias);
	if (where)
		sql_add(sql, &len, " WHERE %s", where);
	if (order)
		sql_add(sql, &len, " ORDER BY %s", order);
	else
		sql_add(sql, &len, " ORDER BY %s.id", t->alias);
	if (one)
		sql_add(sql, &len, " LIMIT 1");
	if ((rc = sql_done(t->name, len, err)) < 0 || (rc = store_prepare(st, sql, out, err)) < 0)
		return rc;
	for (size_t i = 0; i < n_args; i++) {
		int k = (int)i + 1;
		switch (args[i].type) {
		case STORE_ARG_TEXT:
			if (args[i].text)
				store_bind_text(*out, k, args[i].text);
			else
				store_bind_null(*out, k);
			break;
		case STORE_ARG_REAL: store_bind_real(*out, k, args[i].real); break;
		case STORE_ARG_INT: store_bind_int(*out, k, args[i].i); break;
		}
	}
	return 0;
}

int store_row_list(struct store *st, const struct store_table *t, const char *where,
		   const char *order, const struct store_arg *args, size_t n_args,
		   void **out, size_t *n, struct ad_error *err)
{
	struct store_stmt *s;
	char *arr = NULL;
	size_t cap = 0, cnt = 0;
	int rc;

	*out = NULL;
	*n = 0;
	if ((rc = select_rows(st, t, where, order, args, n_args, 0, &s, err)) < 0)
		return rc;
	while ((rc = store_step(st, s, t->what, err)) == 1) {
		if (cnt == cap) {
			size_t nc = cap ? 2 * cap : 16;
			char *p = realloc(arr, nc * t->size);
			if (!p) {
				rc = ad_error_set(err, AD_ERR_NOMEM, "out of memory");
				break;
			}
			arr = p;
			cap = nc;
		}
		read_row(s, t, arr + cnt++ * t->size);
	}
	store_release(st, s);
	if (rc < 0) {
		free(arr);
		return rc;
	}
	*out = arr;
	*n = cnt;
	return 0;
}

int store_row_find(struct store *st, const struct store_table *t, const char *where,
		   const struct store_arg *args, size_t n_args, void *out,
		   struct ad_error *err)
{
	struct store_stmt *s;
	int rc = select_rows(st, t, where, NULL, args, n_args, 1, &s, err);

	if (rc < 0)
		return rc;
	rc = store_step(st, s, t->what, err);
	if (rc == 1)
		read_row(s, t, out);
	store_release(st, s);
	return rc;
}

int store_row_get(struct store *st, const struct store_table *t, int64_t id, void *out,
		  struct ad_error *err)
{
	char where[64];
	struct store_arg a = STORE_ARG_I(id);
	int rc;

	snprintf(where, sizeof where, "%s.id = ?1", t->alias);
	rc = store_row_find(st, t, where, &a, 1, out, err);
	if (rc == 0)
		return ad_error_set(err, AD_ERR_NOTFOUND, "no %s #%lld", t->what, (long long)id);
	return rc < 0 ? rc : 0;
}

int store_row_delete(struct store *st, const char *table, int64_t id, const char *what,
		     struct ad_error *err)
{
	char sql[128];
	struct store_stmt *s;
	int rc;

	snprintf(sql, sizeof sql, "DELETE FROM %s WHERE id = ?1", table);
	if ((rc = store_prepare(st, sql, &s, err)) < 0)
		return rc;
	store_bind_int(s, 1, id);
	rc = store_step(st, s, what, err);
	store_release(st, s);
	if (rc == AD_ERR_NOTFOUND)	/* a foreign key of another row points here */
		return ad_error_set(err, AD_ERR_ARG, "%s #%lld: other records depend on it", what,
				    (long long)id);
	if (rc < 0)
		return rc;
	if (store_changes(st) != 1)
		return ad_error_set(err, AD_ERR_NOTFOUND, "no %s #%lld", what, (long long)id);
	return 0;
}

int store_row_count(struct store *st, const char *table, const char *col, int64_t id,
		    long long *n, struct ad_error *err)
{
	char sql[160];
	struct store_stmt *s;
	int rc;

	snprintf(sql, sizeof sql, "SELECT count(*) FROM %s WHERE %s = ?1", table, col);
	if ((rc = store_prepare(st, sql, &s, err)) < 0)
		return rc;
	store_bind_int(s, 1, id);
	rc = store_step(st, s, "count", err);
	*n = rc == 1 ? store_col_int(s, 0) : 0;
	store_release(st, s);
	return rc < 0 ? rc : 0;
}
