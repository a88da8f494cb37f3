/*
 * store_core_int.h - the connection as the core's own files see it
 * (store_core.c: opening, checks, transactions; store_core_sql.c:
 * statements and rows). The only header that includes sqlite3.h.
 */
#ifndef AN_STORE_CORE_INT_H
#define AN_STORE_CORE_INT_H

#include <sqlite3.h>

#include "analysis/db/store_sql.h"

/* Prepared statements a connection keeps (lookups and the row mechanism). */
#define STORE_STMT_CACHE 48

struct store {
	sqlite3 *db;
	char *path;
	int tx_depth;
	int tx_failed;
	int recovered;			/* store_open found a crash's WAL (store_recovered) */
	/* waiting for another process's lock (store_core.h) */
	double wait_limit_s;
	double wait_start_s;
	int wait_noticed;
	struct ad_error *wait_err;	/* the operation whose log hears about the wait */
	struct {
		char *sql;
		sqlite3_stmt *stmt;
		int busy;		/* handed out, not yet released */
	} cache[STORE_STMT_CACHE];
	unsigned cache_next;
};

/* "PATH: WHAT: sqlite's message", with the code that fits the failure. */
int store_db_fail(struct store *st, struct ad_error *err, const char *what);

#endif
