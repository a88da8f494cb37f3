/* libFuzzer target: `aerodaq db import` of a thrustcurve-db JSON file (analysis/db/store_import_tcdb.c). */
#include "tests/fuzz/fuzz_db.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	return fuzz_db_import(data, size, ".json");
}
