/*
 * test_ric.c - the openMotor motor-file writer (common/format/ric.c):
 * the fixture motor comes out byte for byte as openMotor's own saveFile
 * wrote it (fixtures/openmotor/example.ric) but for the name's quotes; numbers are YAML 1.1 floats
 * that read back exactly; bounds, names, existing files, symlinks and
 * inputs are refused (common/outfile.h).
 * (That openMotor loads and simulates what aerodaq writes is
 * tests/cli/test_burnrate.sh's, where openMotor is installed.)
 */
#include "tests/test.h"

#include <dirent.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "common/format/ric.h"
#include "common/grain.h"
#include "common/outfile.h"
#include "common/util.h"

static void fixture_motor(struct ric_motor *m)
{
	char why[128];

	ric_motor_init(m);
	ad_strlcpy(m->propellant_name, "Nakka - KNSU", sizeof m->propellant_name);
	m->density_kg_m3 = 1800;
	m->a = 1.0073115141607291e-4;
	m->n = 0.319;
	m->p_min_pa = 0;
	m->p_max_pa = 10342500;
	m->temperature_k = 1720;
	m->molar_mass_g_mol = 41.98;
	m->gamma = 1.133;
	CHECK(grain_parse("bates:44,18,72,2", &m->grain, why, sizeof why) == 0);
	m->throat_m = 0.009;
	m->exit_m = 0.022;
}

TEST(fixture_motor_byte_for_byte)
{
	struct ric_motor m;
	struct ad_error err = TEST_ERROR;
	const char *out = test_tmp_path("m.ric");
	char *got, *want;

	fixture_motor(&m);
	CHECK_MSG(ric_write(out, &m, NULL, &err) == 0, "%s", err.msg);
	got = test_read_file(out, NULL);
	want = test_read_file(test_fixture("openmotor/example.ric"), NULL);
	CHECK(got && want);
	/* the name is always single-quoted (PyYAML leaves this one plain) */
	char *q = got ? strstr(got, "name: 'Nakka - KNSU'\n") : NULL;
	CHECK(q != NULL);
	if (q) {
		memmove(q + 6, q + 7, strlen(q + 7) + 1);	/* the opening quote */
		q = strstr(q, "'\n");
		memmove(q, q + 1, strlen(q + 1) + 1);	/* the closing one */
	}
	if (got && want && strcmp(got, want) != 0) {
		size_t i = 0;
		while (got[i] && got[i] == want[i])
			i++;
		test_fail(__FILE__, __LINE__, "differs at byte %zu: '%.40s' vs '%.40s'", i, got + i,
			  want + i);
	}
	free(got);
	free(want);
	/* an existing file: refused, untouched; --force replaces it */
	test_write_file(out, "keep\n");
	CHECK_INT(ric_write(out, &m, NULL, &err), AD_ERR_ARG);
	CHECK(strstr(err.msg, "exists: not replaced (--force replaces it)") != NULL);
	got = test_read_file(out, NULL);
	CHECK_STR(got, "keep\n");
	free(got);
	{
		struct ad_out_opts force = { .flags = AD_OUT_FORCE };
		CHECK(ric_write(out, &m, &force, &err) == 0);
	}
	struct stat sb;
	CHECK(stat(out, &sb) == 0 && sb.st_size > 900);
}

TEST(yaml_floats)
{
	static const struct { double x; const char *want; } c[] = {
		{ 0.044, "0.044" }, { 1800, "1800.0" }, { 1e-5, "1.0e-05" }, { 7e7, "70000000.0" },
		{ 2.5400050800101604e-05, "2.5400050800101604e-05" }, { 1.5e16, "1.5e+16" },
		{ 0.00010073115141607291, "0.00010073115141607291" }, { -0.5, "-0.5" }, { 0, "0.0" },
		{ 1e16, "1.0e+16" }, { 10342500, "10342500.0" }, { 1406.4697609001405, "1406.4697609001405" },
	};
	char buf[48];

	for (size_t i = 0; i < AD_ARRAY_SIZE(c); i++) {
		CHECK(ric_float(c[i].x, buf, sizeof buf) == 0);
		CHECK_STR(buf, c[i].want);
		CHECK(strtod(buf, NULL) == c[i].x);
	}
	CHECK(ric_float(NAN, buf, sizeof buf) == -1);
	CHECK(ric_float(INFINITY, buf, sizeof buf) == -1);
}

TEST(bounds_and_names_refused)
{
	struct ric_motor m;
	struct ad_error err = TEST_ERROR;
	const char *out = test_tmp_path("bad.ric");

	fixture_motor(&m);
	m.a = 3.0;	/* in/(s psi^n) would be ~0.07: still a number openMotor refuses above 2 */
	CHECK_INT(ric_write(out, &m, NULL, &err), AD_ERR_RANGE);
	CHECK(strstr(err.msg, "propellant.tabs[0].a") != NULL);
	fixture_motor(&m);
	m.exit_m = 0.005;
	CHECK_INT(ric_write(out, &m, NULL, &err), AD_ERR_RANGE);
	fixture_motor(&m);
	ad_strlcpy(m.propellant_name, "bad\nname: !!python/object/apply:os.system", sizeof m.propellant_name);
	CHECK_INT(ric_write(out, &m, NULL, &err), AD_ERR_ARG);
	/* a quote is doubled inside the single-quoted scalar */
	fixture_motor(&m);
	ad_strlcpy(m.propellant_name, "Bob's KNSU", sizeof m.propellant_name);
	CHECK(ric_write(out, &m, NULL, &err) == 0);
	char *got = test_read_file(out, NULL);
	CHECK(got && strstr(got, "    name: 'Bob''s KNSU'\n") != NULL);
	free(got);
	/* no temporary file left beside it (common/outfile.h names them .NAME.XXXXXXXX.tmp) */
	DIR *d = opendir(test_tmpdir());
	struct dirent *de;
	while (d && (de = readdir(d)))
		CHECK_MSG(!strstr(de->d_name, ".tmp"), "left behind: %s", de->d_name);
	if (d)
		closedir(d);
}

/* Never through a symlink: refused, or with --force the link itself replaced; never an input. */
TEST(symlinks_and_inputs_refused)
{
	struct ric_motor m;
	struct ad_error err = TEST_ERROR;
	const char *victim = test_tmp_path("victim.txt"), *out = test_tmp_path("link.ric");
	const char *in = test_tmp_path("run.csv");
	struct ad_out_opts force = { .flags = AD_OUT_FORCE, .inputs = &in, .n_inputs = 1 };
	struct stat sb;
	char *got;

	fixture_motor(&m);
	test_write_file(victim, "precious\n");
	unlink(out);
	CHECK_INT(symlink(victim, out), 0);
	CHECK_INT(ric_write(out, &m, NULL, &err), AD_ERR_ARG);
	CHECK(strstr(err.msg, "symbolic link") != NULL);
	CHECK(ric_write(out, &m, &force, &err) == 0);
	CHECK(lstat(out, &sb) == 0 && S_ISREG(sb.st_mode));
	got = test_read_file(victim, NULL);
	CHECK_STR(got, "precious\n");
	free(got);
	test_write_file(in, "time_s,thrust_n\n");
	CHECK_INT(ric_write(in, &m, &force, &err), AD_ERR_ARG);
	CHECK(strstr(err.msg, "is the input") != NULL);
	got = test_read_file(in, NULL);
	CHECK_STR(got, "time_s,thrust_n\n");
	free(got);
}
