/*
 * libFuzzer target: `aerodaq db import` of a RASP .eng file. Besides the
 * import's own rules (fuzz_db.h: a refused file adds nothing and says
 * why), the importer's one-pass reading of a many-motor file must give
 * each motor exactly what the reader gives for it by index
 * (common/format/motor.h): the reader is the independent answer.
 */
#include "tests/fuzz/fuzz_db.h"

#include "analysis/db/store_import_int.h"
#include "common/util.h"

static void same_as_the_reader(const char *path)
{
	struct import_plan plan = { path, "RASP", NULL, 0, 0, 0 };
	struct ad_error err = AD_ERROR_INIT(NULL);
	size_t count = 0;

	if (import_read_motor_file(path, 0, "user", &plan, &err) < 0)
		return;
	for (size_t i = 0; i < plan.n; i++) {
		struct motor_curve want;
		const struct motor_curve *got = &plan.items[i].u.motor.curve;
		char note[sizeof plan.items[i].u.motor.m.note];
		motor_curve_init(&want);
		if (motor_read_eng(path, i, &want, &count, &err) < 0)
			abort();
		ad_strlcpy(note, want.comment, sizeof note);	/* the record keeps 255 bytes */
		if (count != plan.n || want.n != got->n ||
		    strcmp(want.name, plan.items[i].u.motor.m.designation) != 0 ||
		    strcmp(note, plan.items[i].u.motor.m.note) != 0)
			abort();
		for (size_t k = 0; k < want.n; k++)
			if (want.t_s[k] != got->t_s[k] || want.f_n[k] != got->f_n[k])
				abort();
		motor_curve_free(&want);
	}
	import_plan_free(&plan);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	fuzz_db_import(data, size, ".eng");
	same_as_the_reader(fuzz_file(data, size, ".eng"));
	return 0;
}
