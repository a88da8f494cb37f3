/* Rig files: every key, defaults, corrupt files with file:line, calibration rewrite, docs. */
#include <dirent.h>
#include <sys/stat.h>
#include <unistd.h>
#include "tests/test.h"

#include <stdlib.h>

#include "common/util.h"
#include "common/format/rig.h"
#include "daq/wiring.h"



TEST(full_rig_every_section)
{
	static struct rig r;
	struct ad_error err = TEST_ERROR;

	CHECK_INT(rig_load(test_fixture("rigs/full.rig"), &r, &err), 0);
	if (err.msg[0])
		printf("  %s\n", err.msg);
	CHECK_STR(r.name, "50 kgf model-motor stand");
	CHECK_STR(r.device, "sim:stand?motor=fixtures/motors/AeroTech_F32T.eng&seed=1");
	CHECK_NEAR(r.rate_hz, 5000, 0);
	CHECK_NEAR(r.pretrigger_s, 1.5, 0);
	CHECK_INT(r.trigger, RIG_TRIGGER_THRESHOLD);
	CHECK_STR(r.trigger_channel, "thrust");	/* default: first force channel */
	CHECK_NEAR(r.trigger_threshold, 5, 0);
	CHECK_NEAR(r.tail_s, 2, 0);
	CHECK_NEAR(r.max_duration_s, 30, 0);
	CHECK_INT(r.vertical, 1);
	CHECK_INT(r.n_channels, 3);

	const struct rig_channel *t = &r.channels[0];
	CHECK_STR(t->name, "thrust");
	CHECK_STR(t->quantity, "force");
	CHECK_STR(t->unit, "N");
	CHECK_INT(t->subdevice, 0);
	CHECK_INT(t->range, 1);
	CHECK_INT(t->aref, DAQ_AREF_DIFF);
	CHECK_INT(t->cal_order, 1);
	CHECK_NEAR(t->cal_poly[1], 98.0665, 0);
	CHECK_NEAR(t->cal_poly[0], -0.25, 0);
	CHECK_STR(t->cal_date, "2026-12-01");
	CHECK_NEAR(t->cal_uncertainty, 0.05, 0);
	CHECK_INT(t->line, 14);
	CHECK_NEAR(rig_channel_to_physical(t, 1.0), 98.0665 - 0.25, 1e-12);
	struct daq_channel_req req = daq_req_of_channel(t);
	CHECK_STR(req.name, "thrust");
	CHECK_INT(req.subdevice, 0);
	CHECK_INT(req.channel, 0);
	CHECK_INT(req.range, 1);
	CHECK_INT(req.aref, DAQ_AREF_DIFF);

	const struct rig_channel *c = &r.channels[1];
	CHECK_INT(c->subdevice, -1);	/* defaults */
	CHECK_INT(c->aref, DAQ_AREF_GROUND);
	CHECK_INT(c->cal_order, 2);
	CHECK_NEAR(rig_channel_to_physical(c, 2.0), 100 + 200000 * 2 - 3.5 * 4, 1e-9);
	CHECK_NEAR(r.channels[2].cal_poly[1], 1, 0);	/* default slope 1, offset 0 */
	CHECK_NEAR(r.channels[2].cal_poly[0], 0, 0);
	CHECK_INT(rig_find_channel(&r, "yaw"), 2);
	CHECK_INT(rig_find_channel(&r, "nope"), -1);
	CHECK_INT(rig_find_quantity(&r, "pressure"), 1);
	CHECK_INT(rig_find_quantity(&r, "temperature"), -1);

	CHECK_INT(r.igniter.present, 1);
	CHECK_INT(r.igniter.output.analog, 1);
	CHECK_INT(r.igniter.output.subdevice, 1);
	CHECK_NEAR(r.igniter.output.on_value, 5, 0);
	CHECK_INT(r.igniter.continuity_present, 1);
	CHECK_INT(r.igniter.continuity.channel, 7);
	CHECK_NEAR(r.igniter.continuity_min, 0.2, 0);
	CHECK_NEAR(r.igniter.continuity_max, 4.0, 0);
	CHECK_NEAR(r.igniter.arm_timeout_s, 30, 0);
	CHECK_NEAR(r.igniter.countdown_s, 10, 0);
	CHECK_NEAR(r.igniter.pulse_s, 0.5, 0);

	CHECK_INT(r.balance.present, 1);
	CHECK_NEAR(r.balance.inertia_kgm2, 0.0123, 0);
	CHECK_STR(r.balance.angle_channel, "yaw");	/* default: first angle channel */
	CHECK_STR(r.balance.pitot_channel, "chamber");
	CHECK_NEAR(r.balance.release_threshold_deg, 1.5, 0);
	CHECK_NEAR(r.balance.ref_area_m2, 0.0025, 0);
	CHECK_NEAR(r.balance.ref_length_m, 0.056, 0);
}

TEST(defaults_of_a_minimal_rig)
{
	static struct rig r;
	struct ad_error err = TEST_ERROR;
	char path[256];

	snprintf(path, sizeof(path), "%s/min.rig", test_tmpdir());
	test_write_file(path, "[rig]\nname = \"m; n\"\ndevice = sim:stand\nrate_hz = 100\n[channel f]\n"
			 "quantity = force\nunit = lbf\n");
	CHECK_INT(rig_load(path, &r, &err), 0);
	CHECK_STR(r.name, "m; n");	/* the surrounding quotes are stripped */
	CHECK_NEAR(r.pretrigger_s, 1, 0);
	CHECK_INT(r.trigger, RIG_TRIGGER_COMMAND);
	CHECK_NEAR(r.tail_s, 1, 0);
	CHECK_NEAR(r.max_duration_s, 60, 0);
	CHECK_INT(r.vertical, 0);
	CHECK_INT(r.igniter.present, 0);
	CHECK_NEAR(r.igniter.arm_timeout_s, 20, 0);
	CHECK_NEAR(r.igniter.countdown_s, 5, 0);
	CHECK_NEAR(r.igniter.pulse_s, 1, 0);
	CHECK_INT(r.balance.present, 0);
	CHECK_NEAR(r.balance.release_threshold_deg, 2, 0);
}

static void expect_rig_error(const char *name, int line, const char *text)
{
	static struct rig r;
	struct ad_error err = TEST_ERROR;
	char fixture[256], want[4200];
	const char *p;
	int rc;

	snprintf(fixture, sizeof(fixture), "corrupt/rig/%s", name);
	p = test_fixture(fixture);
	rc = rig_load(p, &r, &err);
	CHECK_MSG(rc == AD_ERR_FORMAT, "%s: rc %d (%s)", name, rc, err.msg);
	if (line)
		snprintf(want, sizeof(want), "%s:%d: ", p, line);
	else
		snprintf(want, sizeof(want), "%s: ", p);
	CHECK_MSG(strstr(err.msg, want) == err.msg, "%s: '%s' does not start with '%s'", name,
		  err.msg, want);
	CHECK_MSG(strstr(err.msg, text) != NULL, "%s: '%s' lacks '%s'", name, err.msg, text);
}

TEST(corrupt_rigs_name_file_and_line)
{
	expect_rig_error("unknown-key.rig", 5, "unknown key 'sample_rate' in [rig] (known: name, device");
	expect_rig_error("bad-enum.rig", 5, "trigger: expected one of command, threshold, none; got 'laser'");
	expect_rig_error("out-of-bounds.rig", 4, "rate_hz: 0.5 is out of range [1, 1e+07]");
	expect_rig_error("duplicate-key.rig", 5, "duplicate key 'rate_hz' (first at line 4)");
	expect_rig_error("missing-device.rig", 0, "[rig] lacks the required key 'device'");
	expect_rig_error("slope-and-poly.rig", 10,
			 "give either cal_slope/cal_offset (line 9) or cal_poly (line 10), not both");
	expect_rig_error("pulse-too-long.rig", 11, "pulse_s: 10 s exceeds the hard cap of 3 s");
	expect_rig_error("unknown-section.rig", 9, "unknown section [camera]");
	expect_rig_error("not-a-number.rig", 4, "rate_hz: expected a number, got 'fast'");
	expect_rig_error("no-channel.rig", 0, "no [channel NAME] section");
	expect_rig_error("force-unit.rig", 8, "unit 'psi' is not a force unit");
	expect_rig_error("duplicate-channel.rig", 9, "duplicate section [channel thrust] (first at line 6)");
	expect_rig_error("indented.rig", 5, "continuation of 'rate_hz'");
	expect_rig_error("no-equals.rig", 9, "expected 'key = value'");
	expect_rig_error("bad-poly.rig", 8, "expected numbers");
	expect_rig_error("threshold-missing.rig", 5, "trigger = threshold needs trigger_threshold > 0");
	expect_rig_error("trigger-channel.rig", 5, "trigger_channel 'pressure' is not a [channel]");
	expect_rig_error("binary.rig", 3, "binary data");
}

TEST(channel_limit_and_missing_file)
{
	static struct rig r;
	struct ad_error err = TEST_ERROR;
	char path[256], text[8192];
	size_t len;

	snprintf(path, sizeof(path), "%s/many.rig", test_tmpdir());
	len = (size_t)snprintf(text, sizeof(text), "[rig]\nname = m\ndevice = sim:stand\nrate_hz = 100\n");
	for (int i = 0; i <= RIG_MAX_CHANNELS; i++)
		len += (size_t)snprintf(text + len, sizeof(text) - len, "[channel c%d]\nchannel = %d\n", i, i);
	test_write_file(path, text);
	CHECK_INT(rig_load(path, &r, &err), AD_ERR_FORMAT);
	/* the 17th section header is on line 4 + 2 * 16 + 1 */
	CHECK(strstr(err.msg, ":37: too many channels (at most 16)") != NULL);
	snprintf(path, sizeof(path), "%s/none.rig", test_tmpdir());
	CHECK_INT(rig_load(path, &r, &err), AD_ERR_ARG);
	CHECK(strstr(err.msg, "none.rig: cannot open") != NULL);
}

static int count_lines(const char *s)
{
	int n = 0;
	for (; *s; s++)
		n += *s == '\n';
	return n;
}

/* Line i (0-based) of s into buf. */
static const char *nth_line(const char *s, int i, char *buf, size_t size)
{
	while (i-- > 0 && (s = strchr(s, '\n')))
		s++;
	if (!s)
		return "";
	size_t n = strcspn(s, "\n");
	if (n >= size)
		n = size - 1;
	memcpy(buf, s, n);
	buf[n] = '\0';
	return buf;
}

TEST(update_calibration_in_place)
{
	static struct rig r;
	struct ad_error err = TEST_ERROR;
	char path[256];
	char *before, *after, a[256], b[256];
	struct rig_channel cal = { .cal_order = 1, .cal_poly = { 0.125, 101.5 },
				   .cal_date = "2026-12-12", .cal_uncertainty = 0.02 };

	snprintf(path, sizeof(path), "%s/cal.rig", test_tmpdir());
	before = test_read_file(test_fixture("rigs/full.rig"), NULL);
	test_write_file(path, before);
	CHECK_INT(rig_update_calibration(path, "thrust", &cal, &err), 0);
	after = test_read_file(path, NULL);
	CHECK_INT(count_lines(after), count_lines(before));
	/* only the four cal lines (21..24, 1-based) changed; the comment stays */
	for (int i = 0; i < count_lines(before); i++) {
		nth_line(before, i, a, sizeof(a));
		nth_line(after, i, b, sizeof(b));
		if (i >= 20 && i <= 23)
			CHECK_MSG(strcmp(a, b) != 0, "line %d unchanged: %s", i + 1, b);
		else
			CHECK_MSG(strcmp(a, b) == 0, "line %d: '%s' became '%s'", i + 1, a, b);
	}
	CHECK_STR(nth_line(after, 20, b, sizeof(b)), "cal_slope = 101.5  ; N per V");
	CHECK_STR(nth_line(after, 21, b, sizeof(b)), "cal_offset = 0.125");
	CHECK_STR(nth_line(after, 22, b, sizeof(b)), "cal_date = 2026-12-12");
	CHECK_STR(nth_line(after, 23, b, sizeof(b)), "cal_uncertainty = 0.02");
	CHECK_INT(rig_load(path, &r, &err), 0);
	CHECK_NEAR(r.channels[0].cal_poly[1], 101.5, 0);
	CHECK_NEAR(r.channels[0].cal_uncertainty, 0.02, 0);
	free(after);

	/* polynomial -> linear: cal_poly goes, slope/offset/date/uncertainty come */
	CHECK_INT(rig_update_calibration(path, "chamber", &cal, &err), 0);
	CHECK_INT(rig_load(path, &r, &err), 0);
	CHECK_INT(r.channels[1].cal_order, 1);
	CHECK_NEAR(r.channels[1].cal_poly[0], 0.125, 0);
	after = test_read_file(path, NULL);
	CHECK(strstr(after, "cal_poly") == NULL);
	CHECK(strstr(after, "channel = 1\ncal_slope = 101.5\ncal_offset = 0.125\n"
			    "cal_date = 2026-12-12\ncal_uncertainty = 0.02\n\n[channel yaw]") != NULL);
	free(after);

	/* a section without cal lines gets them after its last key */
	struct rig_channel quad = { .cal_order = 2, .cal_poly = { 0, 1.5, -0.01 },
				    .cal_uncertainty = 0.001 };
	CHECK_INT(rig_update_calibration(path, "yaw", &quad, &err), 0);
	CHECK_INT(rig_load(path, &r, &err), 0);
	CHECK_INT(r.channels[2].cal_order, 2);
	CHECK_NEAR(r.channels[2].cal_poly[2], -0.01, 0);
	after = test_read_file(path, NULL);
	CHECK(strstr(after, "channel = 2\ncal_poly = 0 1.5 -0.01\ncal_uncertainty = 0.001\n\n[igniter]") != NULL);
	free(after);

	CHECK_INT(rig_update_calibration(path, "nope", &cal, &err), AD_ERR_NOTFOUND);
	CHECK(strstr(err.msg, "[channel nope]") != NULL);
	free(before);
}

TEST(update_calibration_keeps_crlf)
{
	char path[256];
	char *after;
	struct ad_error err = TEST_ERROR;
	struct rig_channel cal = { .cal_order = 1, .cal_poly = { 0, 2 } };

	snprintf(path, sizeof(path), "%s/crlf.rig", test_tmpdir());
	test_write_file(path, "[rig]\r\nname = m\r\ndevice = sim:stand\r\nrate_hz = 100\r\n"
			 "[channel f]\r\nquantity = force\r\nunit = N\r\n");
	CHECK_INT(rig_update_calibration(path, "f", &cal, &err), 0);
	after = test_read_file(path, NULL);
	CHECK_STR(after, "[rig]\r\nname = m\r\ndevice = sim:stand\r\nrate_hz = 100\r\n"
			 "[channel f]\r\nquantity = force\r\nunit = N\r\ncal_slope = 2\r\n"
			 "cal_offset = 0\r\ncal_uncertainty = 0\r\n");
	free(after);
}

/* docs/rigfile.md documents every key of the table: the docs cannot drift. */
TEST(docs_list_every_key)
{
	char *buf = NULL, *docs, path[4096];
	size_t len = 0;
	FILE *mem = open_memstream(&buf, &len);
	int keys = 0;

	rig_print_keys(mem, 1);
	fclose(mem);
	snprintf(path, sizeof(path), "%s/../docs/rigfile.md", test_fixture(""));
	docs = test_read_file(path, NULL);
	CHECK_MSG(docs != NULL, "cannot read %s", path);
	for (char *p = buf; docs && (p = strstr(p, "\n| `")); p++) {
		char key[64], want[80];
		char *e = strchr(p + 4, '`');
		if (!e || e - (p + 4) >= (long)sizeof(key))
			continue;
		memcpy(key, p + 4, (size_t)(e - (p + 4)));
		key[e - (p + 4)] = '\0';
		snprintf(want, sizeof(want), "| `%s` |", key);
		CHECK_MSG(strstr(docs, want) != NULL, "docs/rigfile.md lacks key '%s'", key);
		keys++;
	}
	CHECK(keys >= 40);
	free(docs);
	free(buf);
}

/* Random damage to a good rig file: never a crash, always FILE:LINE or FILE: reason. */
TEST(fuzz_mutations_never_crash)
{
	char *good = test_read_file(test_fixture("rigs/full.rig"), NULL);
	size_t n = strlen(good);
	char *buf = malloc(n + 1), path[256];
	unsigned long long s = 77;
	static struct rig r;

	snprintf(path, sizeof(path), "%s/fuzz.rig", test_tmpdir());
	for (int iter = 0; iter < 300; iter++) {
		size_t len = n;
		memcpy(buf, good, n);
		for (int k = 0; k < 1 + iter % 4; k++) {
			s = s * 6364136223846793005ull + 1442695040888963407ull;
			size_t at = (size_t)(s >> 33) % len;
			switch ((s >> 20) % 3) {
			case 0: buf[at] = (char)(s >> 8); break;
			case 1: buf[at] = "[]=;# \n\t"[(s >> 12) % 8]; break;
			default: len = at + 1; break;
			}
		}
		FILE *f = fopen(path, "wb");
		fwrite(buf, 1, len, f);
		fclose(f);
		struct ad_error err = TEST_ERROR;
		if (rig_load(path, &r, &err) != 0 && strncmp(err.msg, path, strlen(path)) != 0) {
			CHECK_MSG(0, "iteration %d: '%s' does not start with the file name", iter,
				  err.msg);
			break;
		}
	}
	free(buf);
	free(good);
}

/* inih's line buffer: a line that would be cut is an error, never cut silently. */
TEST(long_lines_refused_not_cut)
{
	static struct rig r;
	struct ad_error err = TEST_ERROR;
	char path[256], text[1024], dev[300];

	snprintf(path, sizeof(path), "%s/long.rig", test_tmpdir());
	for (int len = 198; len <= 199; len++) {
		/* "device = " is 9 characters; the URI fills the line to len */
		memset(dev, 'a', sizeof(dev));
		memcpy(dev, "sim:stand?x=", 12);
		dev[len - 9] = '\0';
		snprintf(text, sizeof(text), "[rig]\nname = n\ndevice = %s\nrate_hz = 10\n"
			 "[channel c]\n", dev);
		test_write_file(path, text);
		int rc = rig_load(path, &r, &err);
		if (len == 198) {
			CHECK_MSG(rc == 0, "198-character line: %s", err.msg);
			CHECK_INT(strlen(r.device), 198 - 9);
		} else {
			CHECK_INT(rc, AD_ERR_FORMAT);
			CHECK(strstr(err.msg, "long.rig:3: line is longer than 198 characters") != NULL);
		}
	}
}

/* A section header without its ']' is named as such, not as the "duplicate key" it caused. */
TEST(missing_bracket_is_named)
{
	static struct rig r;
	struct ad_error err = TEST_ERROR;
	const char *p = test_tmp_path("bracket.rig");

	test_write_file(p, "[rig]\nname = x\ndevice = sim:stand\nrate_hz = 100\n"
			   "[channel a]\nquantity = force\nunit = N\n"
			   "[channel b\nquantity = force\nunit = N\nchannel = 1\n");
	CHECK_INT(rig_load(p, &r, &err), AD_ERR_FORMAT);
	CHECK_MSG(strstr(err.msg, ":8: expected ']' closing the section header '[channel b'") &&
		  !strstr(err.msg, "duplicate"), "%s", err.msg);
}

/*
 * calibrate on a symlinked rig: the file the link leads to is updated
 * (its permissions kept) and the link stays a link. Before, the link was
 * replaced by a calibrated copy and the real rig stayed uncalibrated.
 */
TEST(update_calibration_through_a_symlink)
{
	static struct rig r;
	struct ad_error err = TEST_ERROR;
	struct rig_channel cal = { .cal_order = 1, .cal_poly = { 0.5, 99.25 } };
	char real[256], link_path[256], target[256];
	struct stat st;
	ssize_t n;

	snprintf(real, sizeof(real), "%s/real-stand.rig", test_tmpdir());
	snprintf(link_path, sizeof(link_path), "%s/stand-link.rig", test_tmpdir());
	test_write_file(real, "[rig]\nname = x\ndevice = sim:stand\nrate_hz = 100\n"
			      "[channel f]\nquantity = force\nunit = N\n");
	CHECK_INT(chmod(real, 0640), 0);
	unlink(link_path);
	CHECK_INT(symlink("real-stand.rig", link_path), 0);	/* relative, as users make them */
	CHECK_INT(rig_update_calibration(link_path, "f", &cal, &err), 0);
	CHECK_INT(lstat(link_path, &st), 0);
	CHECK(S_ISLNK(st.st_mode));
	n = readlink(link_path, target, sizeof(target) - 1);
	CHECK(n > 0);
	target[n > 0 ? n : 0] = '\0';
	CHECK_STR(target, "real-stand.rig");
	CHECK_INT(rig_load(real, &r, &err), 0);
	CHECK(r.channels[0].cal_poly[1] == 99.25 && r.channels[0].cal_poly[0] == 0.5);
	CHECK_INT(stat(real, &st), 0);
	CHECK_INT(st.st_mode & 0777, 0640);
	/* nothing left beside it */
	char *dir_list = NULL;
	size_t len = 0;
	FILE *ls = open_memstream(&dir_list, &len);
	DIR *d = opendir(test_tmpdir());
	struct dirent *de;
	while (d && (de = readdir(d)))
		if (strstr(de->d_name, ".tmp"))
			fprintf(ls, "%s ", de->d_name);
	if (d)
		closedir(d);
	fclose(ls);
	CHECK_MSG(len == 0, "temporary files left: %s", dir_list);
	free(dir_list);
	/* a rewrite that would not parse leaves the file as it was */
	struct rig_channel bad = { .cal_order = 1, .cal_poly = { 0, 2e12 } };
	char *before = test_read_file(real, NULL);
	CHECK_INT(rig_update_calibration(link_path, "f", &bad, &err), AD_ERR_FORMAT);
	CHECK(strstr(err.msg, "would not parse") != NULL);
	char *after = test_read_file(real, NULL);
	CHECK_STR(after, before);
	free(before);
	free(after);
}

/* The chamber keys: role, pressure_reference, ambient_pa and the [motor] section. */
static int load_text(const char *text, struct rig *r, struct ad_error *err)
{
	const char *path = test_tmp_path("chamber.rig");

	test_write_file(path, text);
	return rig_load(path, r, err);
}

#define CHAMBER_RIG_HEAD                                                               \
	"[rig]\nname = c\ndevice = sim:stand\nrate_hz = 1000\nambient_pa = 95000\n"     \
	"[channel thrust]\nquantity = force\nunit = N\n"                                \
	"[channel pc]\nquantity = pressure\nunit = Pa\nchannel = 1\nrole = chamber\n"

TEST(chamber_role_and_motor)
{
	static struct rig r;
	struct ad_error err = TEST_ERROR;

	CHECK_INT(load_text(CHAMBER_RIG_HEAD "pressure_reference = absolute\n"
					     "[motor]\nthroat_mm = 9\nexit_mm = 22\n"
					     "grain = bates:44,18,72,2\nprop_mass_kg = 0.328\n",
			    &r, &err), 0);
	CHECK_NEAR(r.ambient_pa, 95000, 0);
	CHECK_INT(rig_find_role(&r, RIG_ROLE_CHAMBER), 1);
	CHECK_INT(r.channels[1].pressure_reference, RIG_PRESSURE_ABSOLUTE);
	CHECK_INT(r.channels[0].role, RIG_ROLE_NONE);
	CHECK_INT(r.channels[0].pressure_reference, RIG_PRESSURE_GAUGE);
	CHECK_STR(rig_role_name(r.channels[1].role), "chamber");
	CHECK_INT(r.motor.present, 1);
	CHECK_NEAR(r.motor.throat_mm, 9, 0);
	CHECK_NEAR(r.motor.exit_mm, 22, 0);
	CHECK_STR(r.motor.grain, "bates:44,18,72,2");
	CHECK_NEAR(r.motor.prop_mass_kg, 0.328, 0);
	/* without [motor] and ambient_pa: unknown */
	CHECK_INT(load_text("[rig]\nname = c\ndevice = sim:stand\nrate_hz = 1000\n"
			    "[channel thrust]\nquantity = force\nunit = N\n", &r, &err), 0);
	CHECK_INT(r.motor.present, 0);
	CHECK_NEAR(r.ambient_pa, 0, 0);
	CHECK_INT(rig_find_role(&r, RIG_ROLE_CHAMBER), -1);
}

TEST(chamber_keys_refused_with_line)
{
	static struct rig r;
	static const struct { const char *text, *want; } bad[] = {
		{ CHAMBER_RIG_HEAD "[channel p2]\nquantity = pressure\nunit = Pa\nchannel = 2\nrole = chamber\n",
		  "chamber.rig:18: [channel p2] role = chamber: [channel pc] has it already" },
		{ "[rig]\nname = c\ndevice = sim:stand\nrate_hz = 1000\n"
		  "[channel t]\nquantity = force\nunit = N\nrole = chamber\n",
		  "chamber.rig:8: [channel t] role = chamber needs quantity = pressure, not 'force'" },
		{ "[rig]\nname = c\ndevice = sim:stand\nrate_hz = 1000\n[channel pc]\nquantity = pressure\n"
		  "role = thrust\n", "chamber.rig:7: [pc] role: expected one of none, chamber; got 'thrust'" },
		{ CHAMBER_RIG_HEAD "pressure_reference = sealed\n",
		  "expected one of gauge, absolute; got 'sealed'" },
		{ CHAMBER_RIG_HEAD "[motor]\ngrain = bates:44,18,72\n",
		  "chamber.rig:15: [motor] grain: expected bates:OD_MM,CORE_MM,LENGTH_MM,COUNT" },
		{ CHAMBER_RIG_HEAD "[motor]\nthroat_mm = 9\nexit_mm = 5\n",
		  "chamber.rig:16: [motor] exit_mm (5) is smaller than throat_mm (9)" },
		{ CHAMBER_RIG_HEAD "[motor]\n[motor]\n", "duplicate section [motor]" },
		{ CHAMBER_RIG_HEAD "[motor]\nthroat = 9\n", "unknown key 'throat' in [motor]" },
		{ CHAMBER_RIG_HEAD "ambient_pa = 1\n", "unknown key 'ambient_pa' in [channel NAME]" },
	};

	for (size_t i = 0; i < AD_ARRAY_SIZE(bad); i++) {
		struct ad_error err = TEST_ERROR;
		CHECK_INT(load_text(bad[i].text, &r, &err), AD_ERR_FORMAT);
		CHECK_MSG(strstr(err.msg, bad[i].want) != NULL, "case %zu: '%s' lacks '%s'", i, err.msg,
			  bad[i].want);
	}
}
