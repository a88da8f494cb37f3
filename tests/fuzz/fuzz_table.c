/*
 * libFuzzer target: the run-file / foreign-file reader (common/format/runfile.h),
 * its typed channel metadata, and series_load over it.
 */
#include "tests/fuzz/fuzz.h"

#include <math.h>

#include "common/format/runfile.h"
#include "common/format/series.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	const char *path = fuzz_file(data, size, ".csv");
	struct ad_error err = AD_ERROR_INIT(NULL);
	struct ad_table *t = NULL;
	struct series s = { 0 };
	struct series_opts so = { .quantity = "force" };

	if (table_read(path, NULL, &t, &err) == 0) {
		/* a run file's rate and channel numbers were range-checked as read */
		if (t->rate_hz != 0 && !(t->rate_hz >= 1e-3 && t->rate_hz <= 1e8))
			abort();
		for (size_t i = 0; i < t->n_channels; i++)
			if ((t->channels[i].have & RUNFILE_HAVE_MAXDATA) && t->channels[i].maxdata == 0)
				abort();
		(void)runfile_notes(t);
		table_free(t);
	}
	if (series_load(path, &so, &s, &err) == 0)
		series_free(&s);
	return 0;
}
