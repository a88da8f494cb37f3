/*
 * fuzz.h - shared part of the libFuzzer targets (STYLE.md §10, the fuzz
 * tier). Every aerodaq parser reads a file by path, so each input is
 * written to one scratch file per process and handed to the parser; the
 * parser must return 0 or a negative code with a message, never crash,
 * leak or read out of bounds (ASan + UBSan catch that).
 */
#ifndef AD_FUZZ_H
#define AD_FUZZ_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <unistd.h>

#include "common/log.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

/* Writes the input to a per-process file with the given suffix; returns its path. */
static inline const char *fuzz_file(const uint8_t *data, size_t size, const char *suffix)
{
	static char path[128];
	FILE *f;

	snprintf(path, sizeof(path), "/tmp/aerodaq-fuzz-%d%s", (int)getpid(), suffix);
	f = fopen(path, "wb");
	if (!f)
		abort();
	if (size && fwrite(data, 1, size, f) != size)
		abort();
	fclose(f);
	return path;
}

#endif
