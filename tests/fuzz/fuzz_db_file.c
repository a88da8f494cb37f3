/*
 * libFuzzer target: store_open on damaged aerodaq databases. The input
 * is a list of (offset, byte) edits applied to a real database (the
 * thrustcurve-db excerpt imported into it), so that the damage lands in
 * SQLite's structures rather than only in the header. Opening must
 * either succeed on a sound file or refuse it with a message; whatever
 * it does, it must not crash, and when it refuses, the file's bytes
 * must be as they were.
 */
#include "tests/fuzz/fuzz.h"

#include <string.h>

#include "analysis/db/store.h"

static unsigned char *good;
static size_t good_len;

/* A real database, once: the excerpt imported, checkpointed and closed. */
static void make_good(void)
{
	char path[128];
	const char *src = getenv("AERODAQ_SRCDIR");
	char excerpt[1024];
	struct store *st;
	struct ad_error err = AD_ERROR_INIT(NULL);
	FILE *f;

	snprintf(path, sizeof(path), "/tmp/aerodaq-fuzz-good-%d.db", (int)getpid());
	snprintf(excerpt, sizeof(excerpt), "%s/fixtures/db/thrustcurve-excerpt.json",
		 src ? src : ".");
	unlink(path);
	if (store_open(path, &st, &err) < 0 || store_import(st, excerpt, NULL, NULL, &err) < 0)
		abort();
	store_close(st);
	f = fopen(path, "rb");
	if (!f)
		abort();
	fseek(f, 0, SEEK_END);
	good_len = (size_t)ftell(f);
	fseek(f, 0, SEEK_SET);
	good = malloc(good_len);
	if (!good || fread(good, 1, good_len, f) != good_len)
		abort();
	fclose(f);
	unlink(path);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	unsigned char *bytes, *after;
	const char *path;
	struct store *st = NULL;
	struct ad_error err = AD_ERROR_INIT(NULL);
	size_t n;
	FILE *f;

	if (!good)
		make_good();
	bytes = malloc(good_len);
	memcpy(bytes, good, good_len);
	/* 3 bytes per edit: a 16-bit offset in units of 4 and the XOR mask */
	for (size_t i = 0; i + 3 <= size; i += 3) {
		size_t off = ((size_t)data[i] << 8 | data[i + 1]) * 4 % good_len;
		bytes[off] ^= data[i + 2] ? data[i + 2] : 0x80;
	}
	path = fuzz_file(bytes, good_len, ".db");
	if (store_open(path, &st, &err) == 0) {
		/* accepted: it must then be usable */
		struct store_counts c;
		(void)store_count(st, &c, &err);
		store_close(st);
	} else {
		after = malloc(good_len + 1);
		f = fopen(path, "rb");
		n = f ? fread(after, 1, good_len + 1, f) : 0;
		if (f)
			fclose(f);
		if (n != good_len || memcmp(after, bytes, good_len) != 0 || !err.msg[0])
			abort();	/* a refused file was modified */
		free(after);
	}
	free(bytes);
	{
		char wal[160];
		snprintf(wal, sizeof(wal), "%s-wal", path);
		unlink(wal);
		snprintf(wal, sizeof(wal), "%s-shm", path);
		unlink(wal);
	}
	return 0;
}
