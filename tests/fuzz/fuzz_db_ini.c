/* libFuzzer target: `aerodaq db import` of an aerodaq records file (INI, fixtures/db/seed000.ini). */
#include "tests/fuzz/fuzz_db.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	return fuzz_db_import(data, size, ".ini");
}
