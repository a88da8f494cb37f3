/* libFuzzer target: the RASP .eng reader (common/format/motor.h), every motor of the file. */
#include "tests/fuzz/fuzz.h"

#include "common/format/motor.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	const char *path = fuzz_file(data, size, ".eng");
	struct ad_error err = AD_ERROR_INIT(NULL);
	struct motor_list all;
	struct motor_curve m;
	size_t count = 0;

	if (motor_read_all(path, &all, &err) == 0) {
		/* what the reader returns holds its promises */
		for (size_t i = 0; i < all.n; i++)
			for (size_t k = 0; k < all.m[i].n; k++)
				if (all.m[i].f_n[k] < 0 || (k && !(all.m[i].t_s[k] > all.m[i].t_s[k - 1])))
					abort();
		motor_list_free(&all);
	}
	motor_curve_init(&m);
	if (motor_read_eng(path, 0, &m, &count, &err) == 0 && count > 1) {
		motor_curve_free(&m);
		(void)motor_read_eng(path, count - 1, &m, NULL, &err);
	}
	motor_curve_free(&m);
	return 0;
}
