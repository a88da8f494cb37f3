/*
 * libFuzzer target: `aerodaq db import` of an aerodaq records file (INI,
 * fixtures/db/seed000.ini) into a scratch database. A bad file must be
 * refused with a message and add nothing; the database must stay sound.
 */
#include "tests/fuzz/fuzz.h"

#include <string.h>

#include "analysis/store.h"

static struct store *scratch_store(void)
{
	static struct store *st;
	static char path[128];
	struct ad_error err;

	if (!st) {
		snprintf(path, sizeof(path), "/tmp/aerodaq-fuzz-%d.db", (int)getpid());
		unlink(path);
		if (store_open(path, &st, &err) < 0)
			abort();
	}
	return st;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	const char *path = fuzz_file(data, size, ".ini");
	struct store *st = scratch_store();
	struct store_import_result r;
	struct store_counts c0, c1;
	struct ad_error err;

	if (store_count(st, &c0, &err) < 0)
		abort();
	if (store_import(st, path, &r, &err) < 0) {
		/* refused: nothing added, and the message is there */
		if (store_count(st, &c1, &err) < 0 || memcmp(&c0, &c1, sizeof c0) != 0 || !err.msg[0])
			abort();
	}
	return 0;
}
