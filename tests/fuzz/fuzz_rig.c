/* libFuzzer target: the rig-file parser (daq/rig.h). */
#include "tests/fuzz/fuzz.h"

#include "common/format/rig.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	const char *path = fuzz_file(data, size, ".rig");
	struct ad_error err = AD_ERROR_INIT(NULL);
	static struct rig r;

	(void)rig_load(path, &r, &err);
	return 0;
}
