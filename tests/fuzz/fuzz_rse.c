/* libFuzzer target: the RockSim .rse reader on expat (common/format/motor_rse.c). */
#include "tests/fuzz/fuzz.h"

#include "common/format/motor.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	const char *path = fuzz_file(data, size, ".rse");
	struct ad_error err = AD_ERROR_INIT(NULL);
	struct motor_list all;

	if (motor_read_rse_all(path, &all, &err) == 0) {
		for (size_t i = 0; i < all.n; i++)
			for (size_t k = 0; k < all.m[i].n; k++)
				if (all.m[i].f_n[k] < 0 || (k && !(all.m[i].t_s[k] > all.m[i].t_s[k - 1])))
					abort();
		motor_list_free(&all);
	}
	return 0;
}
