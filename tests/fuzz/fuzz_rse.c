/* libFuzzer target: the RockSim .rse reader (analysis/motor.h). */
#include "tests/fuzz/fuzz.h"

#include "common/format/motor.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	const char *path = fuzz_file(data, size, ".rse");
	struct ad_error err = AD_ERROR_INIT(NULL);
	struct motor_curve m;

	motor_curve_init(&m);
	(void)motor_read_rse(path, 0, &m, NULL, &err);
	motor_curve_free(&m);
	return 0;
}
