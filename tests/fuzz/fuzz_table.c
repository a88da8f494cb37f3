/* libFuzzer target: the run-file / foreign-file reader (daq/runfile.h). */
#include "tests/fuzz/fuzz.h"

#include "common/format/runfile.h"
#include "common/format/series.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	const char *path = fuzz_file(data, size, ".csv");
	struct ad_error err = AD_ERROR_INIT(NULL);
	struct ad_table *t = NULL;
	struct series s = { 0 };
	struct series_opts so = { .quantity = "force" };

	if (table_read(path, NULL, &t, &err) == 0)
		table_free(t);
	if (series_load(path, &so, &s, &err) == 0)
		series_free(&s);
	return 0;
}
