/*
 * store_sql.h - the core's SQL for the layers above it inside
 * analysis/db/ (records and importers; not for other modules): nested
 * transactions, prepared statements behind a small typed interface, and
 * one mechanism that reads, inserts, updates, lists and deletes the rows
 * of any record type from a table of its columns. Only the core's .c
 * files include sqlite3.h.
 */
#ifndef AN_STORE_SQL_H
#define AN_STORE_SQL_H

#include <stddef.h>
#include <stdint.h>

#include "analysis/db/store_core.h"

/* migrations[v - 1] takes a database from version v - 1 to v (store_schema.c). */
extern const char *const store_migrations[STORE_SCHEMA_VERSION];

/*
 * Transactions nest by counting: the outermost begin is BEGIN IMMEDIATE
 * (a writer takes the lock at once, so two writers queue in the wait of
 * store_core.h instead of failing on a read-to-write upgrade); only the
 * outermost end commits. store_tx_end(st, rc) with rc != 0 marks the
 * whole transaction failed; the outermost end then rolls back. Returns
 * rc, or the COMMIT failure. err's log sink hears about a long wait.
 */
int store_tx_begin(struct store *st, struct ad_error *err);
int store_tx_end(struct store *st, int rc, struct ad_error *err);

/* ---- statements ------------------------------------------------------ */

/*
 * A prepared statement, kept by the connection for reuse (lookups run
 * the same few statements thousands of times). Give it back with
 * store_release(), which resets it; never keep one across calls.
 */
struct store_stmt;
int store_prepare(struct store *st, const char *sql, struct store_stmt **s,
		  struct ad_error *err);
void store_release(struct store *st, struct store_stmt *s);
/* Resets s for another step with new bindings, keeping it. */
void store_reset(struct store_stmt *s);

void store_bind_text(struct store_stmt *s, int i, const char *v);	/* NULL binds '' */
void store_bind_real(struct store_stmt *s, int i, double v);		/* NAN binds NULL */
void store_bind_int(struct store_stmt *s, int i, int64_t v);
void store_bind_id(struct store_stmt *s, int i, int64_t id);		/* <= 0 binds NULL */
void store_bind_null(struct store_stmt *s, int i);

/*
 * Steps s: 1 a row, 0 done, < 0 an error in err naming what. A UNIQUE
 * violation is AD_ERR_ARG ("WHAT: already exists"), a foreign key that
 * points nowhere AD_ERR_NOTFOUND; callers may reword either.
 */
int store_step(struct store *st, struct store_stmt *s, const char *what,
	       struct ad_error *err);

double store_col_real(struct store_stmt *s, int i);			/* NULL reads NAN */
int64_t store_col_int(struct store_stmt *s, int i);			/* NULL reads 0 */
void store_col_text(struct store_stmt *s, int i, char *buf, size_t size);	/* NULL reads "" */

int64_t store_last_id(struct store *st);
int store_changes(struct store *st);
/* Runs SQL without results (several statements allowed). */
int store_exec(struct store *st, const char *sql, struct ad_error *err);
/* The integer the query's first column gives (0 when it returns no row). */
int store_query_int(struct store *st, const char *sql, long long *v, struct ad_error *err);

/* Current UTC time, ISO 8601 with milliseconds, into buf. */
void store_now_utc(char *buf, size_t size);

/* ---- rows of a record type ------------------------------------------ */

enum store_col_type {
	STORE_TEXT,	/* char[size] member */
	STORE_TEXT_PTR,	/* const char * member: written, never read back */
	STORE_REAL,	/* double; NAN <-> NULL */
	STORE_INT,	/* int64_t */
	STORE_ID,	/* int64_t id of another row; 0 <-> NULL */
	STORE_SIZE,	/* size_t count */
};

/* Column flags. */
#define STORE_COL_RO 1u		/* read only: the id, joined or computed values */
#define STORE_COL_CREATED 2u	/* text set to the time of the insert */
#define STORE_COL_UPDATED 4u	/* text set to the time of every insert and update */
#define STORE_COL_NOUPDATE 8u	/* written by the insert only */

struct store_col {
	const char *name;	/* column of the table */
	const char *expr;	/* what a select reads; NULL: ALIAS.NAME */
	unsigned char type;	/* enum store_col_type */
	unsigned char flags;
	size_t offset, size;	/* the member in the record struct */
};

/* A record type: its table, how a select reads it, its columns. */
struct store_table {
	const char *name;	/* "motors" */
	const char *alias;	/* "m": the table's alias in from and in expr */
	const char *from;	/* FROM clause with joins; NULL: "NAME ALIAS" */
	const char *what;	/* "motor", for messages */
	const struct store_col *cols;
	size_t n_cols;
	size_t size;		/* sizeof the record struct */
	void (*init)(void *rec);	/* sets unknown numbers to NAN; NULL: zeroed */
};

#define STORE_COL(type, flags, name, expr, st, member)                                 \
	{ name, expr, type, flags, offsetof(struct st, member),                          \
	  sizeof(((struct st *)0)->member) }

/* A parameter ?N of a where clause. */
struct store_arg {
	enum { STORE_ARG_TEXT, STORE_ARG_REAL, STORE_ARG_INT } type;
	const char *text;
	double real;
	int64_t i;
};
#define STORE_ARG_T(v) { STORE_ARG_TEXT, (v), 0, 0 }
#define STORE_ARG_I(v) { STORE_ARG_INT, NULL, 0, (v) }
#define STORE_ARG_R(v) { STORE_ARG_REAL, NULL, (v), 0 }

/* Inserts rec (every column that is not read only); *id (may be NULL) gets its id. */
int store_row_insert(struct store *st, const struct store_table *t, const void *rec,
		     int64_t *id, struct ad_error *err);
/* Writes rec over row id; AD_ERR_NOTFOUND when there is none. */
int store_row_update(struct store *st, const struct store_table *t, const void *rec,
		     int64_t id, struct ad_error *err);
/*
 * Reads the rows WHERE where (NULL: all) ORDER BY order (NULL: id) into
 * a malloc'd array of records (*out, *n; the caller frees *out).
 */
int store_row_list(struct store *st, const struct store_table *t, const char *where,
		   const char *order, const struct store_arg *args, size_t n_args,
		   void **out, size_t *n, struct ad_error *err);
/* The first row WHERE where into out: 1 found, 0 none, < 0 error. */
int store_row_find(struct store *st, const struct store_table *t, const char *where,
		   const struct store_arg *args, size_t n_args, void *out,
		   struct ad_error *err);
/* Row id into out; AD_ERR_NOTFOUND "no WHAT #ID". */
int store_row_get(struct store *st, const struct store_table *t, int64_t id, void *out,
		  struct ad_error *err);
/* Deletes row id of table; AD_ERR_NOTFOUND "no WHAT #ID" when there is none. */
int store_row_delete(struct store *st, const char *table, int64_t id, const char *what,
		     struct ad_error *err);
/* Rows of table whose col is id. */
int store_row_count(struct store *st, const char *table, const char *col, int64_t id,
		    long long *n, struct ad_error *err);

#endif
