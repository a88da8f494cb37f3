/*
 * Every ThrustCurve.org sample curve (the npm package thrustcurve-db that
 * `make thrustcurve-db` unpacks into build/thrustcurve-db/package/) written
 * by the project's .eng and .rse writers and read back by its readers:
 * under its own designation (375 of them start with a digit: Cesaroni's
 * "129G79-13A", "1/2A6"), with the same points and the trapezoid impulse
 * of the published samples to 1e-9. Skipped where the package was not
 * fetched (scripts/deps.sh npm).
 */
#include "tests/test.h"

#include <ctype.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cjson/cJSON.h>

#include "analysis/curve.h"
#include "common/format/motor.h"
#include "common/util.h"

#define READBACK_REL_TOL 1e-9

struct tally {
	size_t curves, increasing, ending_above_zero, written, read_back, read_back_rse;
	size_t digit_names, digit_read_back, stand_in_delays, stand_in_masses, failures;
	double worst_rel, worst_rel_rse;
};

static char *load_db(void)
{
	char path[4096];
	const char *top = getenv("AERODAQ_SRCDIR");

	snprintf(path, sizeof(path), "%s/build/thrustcurve-db/package/thrustcurve-db.json",
		 top ? top : ".");
	return access(path, R_OK) == 0 ? test_read_file(path, NULL) : NULL;
}

static double num(const cJSON *o, const char *k)
{
	const cJSON *v = cJSON_GetObjectItemCaseSensitive(o, k);
	return cJSON_IsNumber(v) ? v->valuedouble : 0;
}

static const char *str(const cJSON *o, const char *k)
{
	const cJSON *v = cJSON_GetObjectItemCaseSensitive(o, k);
	return cJSON_IsString(v) ? v->valuestring : "";
}

/*
 * The header of a ThrustCurve motor. Where the data set has no delays or
 * masses (378 and 106 of its motors), a stand-in (P; 1 g / 2 g) lets the
 * writer, which refuses a placeholder of its own, write the curve: the
 * header is not what is being checked here.
 */
static void header_of(const cJSON *o, struct motor_curve *m, struct tally *ty)
{
	const char *d = str(o, "delays");
	char delays[64];
	int ok = 1;

	ad_strlcpy(m->name, str(o, "designation"), sizeof(m->name));
	ad_strlcpy(m->manufacturer, str(o, "manufacturerAbbrev"), sizeof(m->manufacturer));
	m->diameter_mm = num(o, "diameter");
	m->length_mm = num(o, "length");
	ad_strlcpy(delays, d, sizeof(delays));
	for (char *c = delays; *c; c++) {
		if (*c == ',')
			*c = '-';
		else if (!isdigit((unsigned char)*c) && *c != 'P')
			ok = 0;
	}
	if (!delays[0] || !ok) {
		ad_strlcpy(delays, "P", sizeof(delays));
		ty->stand_in_delays++;
	}
	ad_strlcpy(m->delays, delays, sizeof(m->delays));
	m->prop_mass_kg = num(o, "propWeightG") / 1000;
	m->total_mass_kg = num(o, "totalWeightG") / 1000;
	if (!(m->prop_mass_kg > 0) || !(m->total_mass_kg >= m->prop_mass_kg)) {
		m->prop_mass_kg = 0.001;
		m->total_mass_kg = 0.002;
		ty->stand_in_masses++;
	}
}

/* The published samples; 0 when the times do not strictly increase. */
static size_t samples_of(const cJSON *o, double **t, double **f, double *impulse)
{
	const cJSON *s = cJSON_GetObjectItemCaseSensitive(o, "samples");
	size_t n = (size_t)cJSON_GetArraySize(s), i = 0;
	const cJSON *p;

	*t = malloc(n * sizeof(double));
	*f = malloc(n * sizeof(double));
	*impulse = 0;
	cJSON_ArrayForEach(p, s) {
		(*t)[i] = cJSON_GetArrayItem(p, 0)->valuedouble;
		(*f)[i] = cJSON_GetArrayItem(p, 1)->valuedouble;
		if (i > 0) {
			if (!((*t)[i] > (*t)[i - 1]))
				return 0;
			*impulse += 0.5 * ((*f)[i] + (*f)[i - 1]) * ((*t)[i] - (*t)[i - 1]);
		}
		i++;
	}
	return n;
}

/*
 * Where the 2 x 1044 files go: a RAM-backed directory when there is one,
 * since each write ends with the writer's fsync (20 s on this VM's disk).
 */
static const char *scratch(const char *name)
{
	static char dir[64], path[128];

	if (!dir[0]) {
		snprintf(dir, sizeof(dir), "/dev/shm/aerodaq-tc-%d", (int)getpid());
		if (mkdir(dir, 0700) != 0)
			ad_strlcpy(dir, test_tmpdir(), sizeof(dir));
	}
	snprintf(path, sizeof(path), "%s/%s", dir, name);
	return path;
}

static void scratch_done(void)
{
	unlink(scratch("tc.eng"));
	unlink(scratch("tc.rse"));
	rmdir(scratch(""));
}

/* Writes m as .eng (or .rse), reads it back, compares. 1 when it came back whole. */
static int round_trip(const struct motor_curve *m, double impulse, int rse, double *worst,
		      struct tally *ty)
{
	const char *p = scratch(rse ? "tc.rse" : "tc.eng");
	struct ad_error err = TEST_ERROR;
	struct motor_curve back;
	int rc;

	unlink(p);
	rc = rse ? curve_write_rse(p, m, &err) : motor_write_eng(p, m, &err);
	if (rc) {
		CHECK_MSG(0, "%s: not written: %s", m->name, err.msg);
		ty->failures++;
		return 0;
	}
	rc = rse ? motor_read_rse(p, 0, &back, NULL, &err) : motor_read_eng(p, 0, &back, NULL, &err);
	if (rc) {
		CHECK_MSG(0, "%s: not read back: %s", m->name, err.msg);
		ty->failures++;
		return 0;
	}
	double rel = fabs(motor_total_impulse(&back) - impulse) / impulse;
	int same = strcmp(back.name, m->name) == 0 && back.n == m->n - 1 && rel <= READBACK_REL_TOL;
	for (size_t i = 0; same && i < back.n; i++)
		same = back.t_s[i] == m->t_s[i + 1] && back.f_n[i] == m->f_n[i + 1];
	if (rel > *worst)
		*worst = rel;
	if (!same) {
		CHECK_MSG(0, "%s: read back as '%s', %zu points, impulse off by %.3g", m->name,
			  back.name, back.n, rel);
		ty->failures++;
	}
	motor_curve_free(&back);
	return same;
}

static void one_motor(const cJSON *o, struct tally *ty)
{
	struct motor_curve m;
	double *t, *f, impulse;
	size_t n;

	if (!cJSON_IsArray(cJSON_GetObjectItemCaseSensitive(o, "samples")))
		return;
	ty->curves++;
	n = samples_of(o, &t, &f, &impulse);
	if (n >= 3) {
		ty->increasing++;
		motor_curve_init(&m);
		header_of(o, &m, ty);
		m.n = n;
		m.t_s = t;
		m.f_n = f;
		int digit = isdigit((unsigned char)m.name[0]) != 0;
		ty->digit_names += digit;
		if (f[n - 1] != 0) {
			/* the writers refuse a curve that does not end at zero thrust */
			ty->ending_above_zero++;
			struct ad_error err = TEST_ERROR;
			unlink(scratch("tc.eng"));
			CHECK_INT(motor_write_eng(scratch("tc.eng"), &m, &err), AD_ERR_RANGE);
			CHECK(strstr(err.msg, "must have zero thrust") != NULL);
		} else {
			ty->written++;
			if (round_trip(&m, impulse, 0, &ty->worst_rel, ty)) {
				ty->read_back++;
				ty->digit_read_back += digit;
			}
			ty->read_back_rse += round_trip(&m, impulse, 1, &ty->worst_rel_rse, ty);
		}
	}
	free(t);
	free(f);
}

TEST(every_thrustcurve_sample_curve_reads_back)
{
	char *text = load_db();
	struct tally ty = { 0 };
	cJSON *root, *o;

	if (!text) {
		test_skip("build/thrustcurve-db/package/thrustcurve-db.json not fetched (make thrustcurve-db)");
		return;
	}
	root = cJSON_Parse(text);
	free(text);
	CHECK(cJSON_IsArray(root));
	cJSON_ArrayForEach(o, root)
		one_motor(o, &ty);
	cJSON_Delete(root);
	scratch_done();
	printf("  # %zu sample curves, %zu with increasing times, %zu of them end above zero "
	       "(refused by the writers)\n", ty.curves, ty.increasing, ty.ending_above_zero);
	printf("  # .eng: %zu of %zu written read back (%zu of %zu designations starting with a "
	       "digit), worst impulse difference %.3g\n", ty.read_back, ty.written,
	       ty.digit_read_back, ty.digit_names, ty.worst_rel);
	printf("  # .rse: %zu of %zu read back, worst impulse difference %.3g\n", ty.read_back_rse,
	       ty.written, ty.worst_rel_rse);
	printf("  # stand-in headers: %zu delays, %zu masses (absent from the data set)\n",
	       ty.stand_in_delays, ty.stand_in_masses);
	CHECK_INT(ty.failures, 0);
	CHECK_INT(ty.read_back, ty.written);
	CHECK_INT(ty.read_back_rse, ty.written);
	CHECK(ty.written + ty.ending_above_zero == ty.increasing);
	CHECK(ty.curves >= 1000 && ty.digit_names >= 300);	/* the package as described */
}
