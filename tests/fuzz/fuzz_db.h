/*
 * fuzz_db.h - shared body of the `aerodaq db import` fuzz targets
 * (fuzz_db_ini.c, fuzz_db_json.c): the input, written with the importer's
 * suffix, is imported into one scratch database per process. A refused
 * file must add nothing and leave a message; the database stays sound.
 */
#ifndef AD_FUZZ_DB_H
#define AD_FUZZ_DB_H

#include "tests/fuzz/fuzz.h"

#include <string.h>

#include "analysis/db/store.h"

static inline struct store *fuzz_scratch_store(void)
{
	static struct store *st;
	static char path[128];
	struct ad_error err = AD_ERROR_INIT(NULL);

	if (!st) {
		snprintf(path, sizeof(path), "/tmp/aerodaq-fuzz-%d.db", (int)getpid());
		unlink(path);
		if (store_open(path, &st, &err) < 0)
			abort();
	}
	return st;
}

static inline int fuzz_db_import(const uint8_t *data, size_t size, const char *suffix)
{
	const char *path = fuzz_file(data, size, suffix);
	struct store *st = fuzz_scratch_store();
	struct store_import_result r;
	struct store_counts c0, c1;
	struct ad_error err = AD_ERROR_INIT(NULL);

	if (store_count(st, &c0, &err) < 0)
		abort();
	if (store_import(st, path, NULL, &r, &err) < 0) {
		/* refused: nothing added, and the message is there */
		if (store_count(st, &c1, &err) < 0 || memcmp(&c0, &c1, sizeof c0) != 0 || !err.msg[0])
			abort();
	}
	return 0;
}

#endif
