/* libFuzzer target: the RASP .eng reader (analysis/motor.h). */
#include "tests/fuzz/fuzz.h"

#include "common/format/motor.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	const char *path = fuzz_file(data, size, ".eng");
	struct ad_error err = AD_ERROR_INIT(NULL);
	struct motor_curve m;
	size_t count = 0;

	motor_curve_init(&m);
	if (motor_read_eng(path, 0, &m, &count, &err) == 0 && count > 1) {
		motor_curve_free(&m);
		motor_curve_init(&m);
		(void)motor_read_eng(path, count - 1, &m, NULL, &err);
	}
	motor_curve_free(&m);
	return 0;
}
