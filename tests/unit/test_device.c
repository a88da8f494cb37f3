/*
 * Device interface: the same conformance body runs against every URI in
 * conformance_uris[] (STYLE.md §6) and against AERODAQ_CONFORMANCE_URI,
 * plus URI parsing and replay specifics.
 *
 * The body is one test per URI and check (conformance_ID_CHECK). A check
 * that needs a capability (enum daq_cap) runs where the device has it;
 * where it has not, the calls it guards must refuse with
 * AD_ERR_UNSUPPORTED, and the check counts as skipped.
 */
#include "tests/test.h"

#include <stdint.h>
#include <stdlib.h>

#include <cJSON.h>

#include "common/util.h"
#include "daq/backend.h"
#include "daq/device.h"

/*
 * ---- The URIs the conformance body runs against ----------------------
 * "@FIX@" is replaced by the fixtures directory. Each backend's engineer
 * adds its URIs here, and a CONFORMANCE_TESTS line below (counted
 * acquisitions must end by themselves). Any other device, such as the
 * comedi_test board in the VM of `make check-comedi`, runs the same body
 * through the environment:
 *   AERODAQ_CONFORMANCE_URI=comedi:/dev/comedi0 [AERODAQ_CONFORMANCE_CHANNELS=2]
 *   [AERODAQ_CONFORMANCE_RATE_HZ=1000] build/tests/test_device [conformance_env_CHECK]
 */
struct conformance_uri {
	const char *uri;
	size_t n_channels;	/* channels to configure: 0 .. n-1 */
	double rate_hz;		/* rate to ask for */
};

enum { REPLAY_MAX, REPLAY_REALTIME, STAND_G80, STAND_F32_12BIT, BALANCE, CONFORMANCE_ENV };

static const struct conformance_uri conformance_uris[] = {
	[REPLAY_MAX] = { "replay:@FIX@/runs/replay-2ch.csv?speed=max", 2, 1000 },
	[REPLAY_REALTIME] = { "replay:@FIX@/runs/replay-2ch.csv", 1, 1000 },	/* one channel */
	[STAND_G80] = { "sim:stand?motor=@FIX@/motors/AeroTech_G80T.eng&seed=1&speed=max", 2, 5000 },
	[STAND_F32_12BIT] = { "sim:stand?motor=@FIX@/motors/AeroTech_F32T.eng&seed=2&bits=12&speed=max",
			      1, 1000 },
	[BALANCE] = { "sim:balance?airspeed_mps=15&seed=2&speed=max", 3, 1000 },
};
/* ----------------------------------------------------------------------- */

#define URI_MAX 8192
#define CONF_MAX_CHANNELS 16

/* uri with "@FIX@" replaced by the fixtures directory, in buf. */
static const char *expand_into(const char *uri, char *buf, size_t size)
{
	const char *at = strstr(uri, "@FIX@");
	char fix[2048];

	ad_strlcpy(fix, test_fixture(""), sizeof(fix));
	if (fix[0] && fix[strlen(fix) - 1] == '/')
		fix[strlen(fix) - 1] = '\0';
	if (!at)
		return uri;
	snprintf(buf, size, "%.*s%s%s", (int)(at - uri), uri, fix, at + 5);
	return buf;
}
/* The expansion in a buffer of the enclosing block. */
#define EXPAND(uri) expand_into((uri), (char[URI_MAX]){ 0 }, URI_MAX)

/* The environment's URI; 0 when AERODAQ_CONFORMANCE_URI is not set. */
static int conformance_env(struct conformance_uri *cu)
{
	const char *uri = getenv("AERODAQ_CONFORMANCE_URI");
	const char *nch = getenv("AERODAQ_CONFORMANCE_CHANNELS");
	const char *rate = getenv("AERODAQ_CONFORMANCE_RATE_HZ");
	long n = 1;
	double r = 1000;

	if (!uri || !*uri)
		return 0;
	if (nch && (ad_parse_long(nch, &n) != 0 || n < 1 || n > CONF_MAX_CHANNELS))
		CHECK_MSG(0, "AERODAQ_CONFORMANCE_CHANNELS = '%s': expected 1..%d", nch,
			  CONF_MAX_CHANNELS);
	if (rate && (ad_parse_double(rate, &r) != 0 || !(r > 0)))
		CHECK_MSG(0, "AERODAQ_CONFORMANCE_RATE_HZ = '%s': expected a rate > 0", rate);
	*cu = (struct conformance_uri){ uri, (size_t)n, r };
	return !test_failed();
}

static const char *jstr(const cJSON *o, const char *key)
{
	const cJSON *v = cJSON_GetObjectItemCaseSensitive(o, key);
	return cJSON_IsString(v) ? v->valuestring : "";
}

static double jnum(const cJSON *o, const char *key)
{
	const cJSON *v = cJSON_GetObjectItemCaseSensitive(o, key);
	return cJSON_IsNumber(v) ? v->valuedouble : NAN;
}

/* The first subdevice of the description whose type is one of types ("do|dio"). */
static const cJSON *find_subdevice(const cJSON *d, const char *types)
{
	const cJSON *sd;

	cJSON_ArrayForEach(sd, cJSON_GetObjectItemCaseSensitive(d, "subdevices")) {
		const char *t = jstr(sd, "type");
		size_t n = strlen(t);
		for (const char *p = types; n && (p = strstr(p, t)) != NULL; p += n)
			if ((p == types || p[-1] == '|') && (p[n] == '|' || p[n] == '\0'))
				return sd;
	}
	return NULL;
}

static void request_channels(struct daq_channel_req *ch, size_t n)
{
	for (size_t i = 0; i < n; i++)
		ch[i] = (struct daq_channel_req){ "conf", -1, (int)i, 0, DAQ_AREF_GROUND };
}

/* ---- the checks ------------------------------------------------------- */

/* Errors first: nothing may be left half configured. */
static void check_stream_errors(struct daq_device *dev, const struct conformance_uri *cu)
{
	struct ad_error err = TEST_ERROR;
	struct daq_channel_req ch[CONF_MAX_CHANNELS];
	struct daq_stream_config cfg = { 0, cu->n_channels, ch, 300, 0 };

	request_channels(ch, cu->n_channels);
	CHECK_INT(daq_stream_start(dev, &err), AD_ERR_ARG);	/* before configure */
	cfg.rate_hz = 0;
	CHECK_INT(daq_stream_configure(dev, &cfg, &err), AD_ERR_ARG);
	cfg.rate_hz = NAN;
	CHECK_INT(daq_stream_configure(dev, &cfg, &err), AD_ERR_ARG);
	cfg.rate_hz = cu->rate_hz;
	ch[0].channel = 9999;
	ch[0].name = "bogus";
	CHECK(daq_stream_configure(dev, &cfg, &err) < 0);
	CHECK_MSG(strstr(err.msg, "bogus") != NULL, "bad-channel message '%s' lacks the name",
		  err.msg);
	CHECK_INT(daq_stream_read(dev, (uint32_t[16]){ 0 }, 1, 0, &err), AD_ERR_ARG); /* not started */
}

/* The channel facts: the conversion maps the raw span onto the range (within 1 %). */
static void check_channel_facts(struct daq_device *dev, size_t n_channels)
{
	struct daq_channel_info in;

	for (size_t i = 0; i < n_channels; i++) {
		CHECK_INT(daq_channel_info(dev, i, &in), 0);
		CHECK(in.maxdata > 0);
		CHECK(in.range_min < in.range_max);
		double lo = daq_raw_to_range(&in.conv, 0), hi = daq_raw_to_range(&in.conv, in.maxdata);
		double span = in.range_max - in.range_min;
		CHECK_NEAR(lo, in.range_min, 0.01 * span);
		CHECK_NEAR(hi, in.range_max, 0.01 * span);
		CHECK(in.conv_source[0] != '\0');
	}
	CHECK_INT(daq_channel_info(dev, n_channels, &in), AD_ERR_ARG);
}

/* A counted acquisition ends by itself with exactly its scans, each within maxdata. */
static void check_counted_stream(struct daq_device *dev, size_t nch, uint64_t want_scans)
{
	struct ad_error err = TEST_ERROR;
	uint32_t *buf = malloc(64 * nch * sizeof(uint32_t));
	uint32_t maxdata[CONF_MAX_CHANNELS];
	uint64_t total = 0;
	int reads = 0;
	long n;

	for (size_t c = 0; c < nch; c++) {
		struct daq_channel_info in;
		daq_channel_info(dev, c, &in);
		maxdata[c] = in.maxdata;
	}
	CHECK_MSG(daq_stream_start(dev, &err) == 0, "start: %s", err.msg);
	for (;;) {
		n = daq_stream_read(dev, buf, 64, 1000, &err);
		if (n == AD_ERR_AGAIN)
			continue;
		if (n <= 0)
			break;
		reads++;
		CHECK(n <= 64);
		for (long k = 0; k < n * (long)nch; k++)
			if (buf[k] > maxdata[(size_t)k % nch]) {
				CHECK_MSG(0, "raw %u above maxdata %u", buf[k], maxdata[(size_t)k % nch]);
				break;
			}
		total += (uint64_t)n;
		if (total > want_scans)
			break;
	}
	CHECK_MSG(n == 0, "read ended with %ld (%s)", n, err.msg);
	CHECK_INT(total, want_scans);
	CHECK(reads >= (int)(want_scans / 64));
	CHECK_INT(daq_stream_read(dev, buf, 64, 0, &err), 0);	/* stays ended */
	CHECK_INT(daq_stream_stop(dev), 0);
	CHECK_INT(daq_stream_stop(dev), 0);	/* twice is safe */
	free(buf);
}

static void conf_stream(struct daq_device *dev, const struct conformance_uri *cu)
{
	struct ad_error err = TEST_ERROR;
	struct daq_channel_req ch[CONF_MAX_CHANNELS];
	struct daq_stream_config cfg = { cu->rate_hz, cu->n_channels, ch, 300, 0 };

	CHECK(daq_backend(dev) && daq_backend(dev)[0]);
	CHECK(daq_board_name(dev) && daq_board_name(dev)[0]);
	CHECK_STR(daq_uri(dev), cu->uri);
	check_stream_errors(dev, cu);
	request_channels(ch, cu->n_channels);
	CHECK_MSG(daq_stream_configure(dev, &cfg, &err) == 0, "configure: %s", err.msg);
	CHECK(daq_rate_hz(dev) > 0);
	CHECK_INT(daq_n_channels(dev), cu->n_channels);
	check_channel_facts(dev, cu->n_channels);
	check_counted_stream(dev, cu->n_channels, cfg.n_scans);
}

/*
 * The description: the device's own names, an analog-input subdevice with
 * the channels streamed and its ranges, named channels where it lists
 * them; what the URI promises the device has.
 */
static void conf_describe(struct daq_device *dev, const struct conformance_uri *cu)
{
	struct ad_error err = TEST_ERROR;
	const cJSON *ai, *r, *c;
	cJSON *d = NULL;
	size_t n = 0;

	CHECK_INT(daq_uri_caps(cu->uri) & ~daq_caps(dev), 0);
	CHECK_MSG(daq_describe(dev, &d, &err) == 0, "describe: %s", err.msg);
	if (!d)
		return;
	CHECK_STR(jstr(d, "uri"), daq_uri(dev));
	CHECK_STR(jstr(d, "backend"), daq_backend(dev));
	CHECK_STR(jstr(d, "board"), daq_board_name(dev));
	ai = find_subdevice(d, "ai");
	CHECK_MSG(ai != NULL, "no analog-input subdevice described");
	if (ai) {
		CHECK(jnum(ai, "n_channels") >= (double)cu->n_channels);
		CHECK(jnum(ai, "maxdata") > 0);
		cJSON_ArrayForEach(r, cJSON_GetObjectItemCaseSensitive(ai, "ranges")) {
			CHECK(jnum(r, "min") < jnum(r, "max"));
			n++;
		}
		CHECK_MSG(n > 0, "the analog-input subdevice lists no range");
	}
	n = 0;
	cJSON_ArrayForEach(c, cJSON_GetObjectItemCaseSensitive(d, "channels")) {
		CHECK_INT(jnum(c, "channel"), n);
		CHECK_MSG(jstr(c, "name")[0], "channel %zu has no name", n);
		CHECK(jnum(c, "maxdata") > 0 && jnum(c, "range_min") < jnum(c, "range_max"));
		n++;
	}
	CHECK(!cJSON_GetObjectItemCaseSensitive(d, "channels") || n >= cu->n_channels);
	cJSON_Delete(d);
}

/* A single reading lies in channel 0's range; a bad channel is named. */
static void conf_read_single(struct daq_device *dev, const struct conformance_uri *cu)
{
	struct ad_error err = TEST_ERROR;
	struct daq_channel_req ch = { "conf", -1, 0, 0, DAQ_AREF_GROUND };
	struct daq_stream_config cfg = { cu->rate_hz, 1, &ch, 1, 0 };
	struct daq_channel_info in;
	double v = NAN;

	CHECK_MSG(daq_stream_configure(dev, &cfg, &err) == 0, "configure: %s", err.msg);
	CHECK_INT(daq_channel_info(dev, 0, &in), 0);
	CHECK_MSG(daq_read_single(dev, &ch, &v, &err) == 0, "read_single: %s", err.msg);
	CHECK_MSG(v >= in.range_min && v <= in.range_max, "reading %g outside %g..%g", v,
		  in.range_min, in.range_max);
	ch = (struct daq_channel_req){ "bogus", -1, 9999, 0, DAQ_AREF_GROUND };
	CHECK(daq_read_single(dev, &ch, &v, &err) < 0);
	CHECK_MSG(strstr(err.msg, "bogus") || strstr(err.msg, "9999"),
		  "bad-channel message '%s' names neither the channel nor its number", err.msg);
}

/* The output line of the description: set only once configured, low at configure. */
static void conf_output(struct daq_device *dev, const struct conformance_uri *cu)
{
	struct ad_error err = TEST_ERROR;
	struct daq_output_req req = { -1, 0, 0, 0.0, 0 };
	const cJSON *sd, *r;
	cJSON *d = NULL;

	(void)cu;
	CHECK_INT(daq_output_set(dev, 1, &err), AD_ERR_ARG);	/* before configure */
	CHECK_MSG(daq_describe(dev, &d, &err) == 0, "describe: %s", err.msg);
	sd = d ? find_subdevice(d, "do|dio") : NULL;
	if (!sd && d && (sd = find_subdevice(d, "ao")) != NULL) {
		/* an analog line: on at half the top of range 0 (off is its 0 V or minimum) */
		r = cJSON_GetArrayItem(cJSON_GetObjectItemCaseSensitive(sd, "ranges"), 0);
		req.analog = 1;
		req.on_value = r ? 0.5 * jnum(r, "max") : NAN;
	}
	if (!sd) {
		cJSON_Delete(d);
		test_skip("%s: DAQ_CAP_OUTPUT, but no output subdevice on this board", cu->uri);
		return;
	}
	req.subdevice = (int)jnum(sd, "index");
	cJSON_Delete(d);
	CHECK_MSG(daq_output_configure(dev, &req, &err) == 0, "output_configure: %s", err.msg);
	CHECK_MSG(daq_output_set(dev, 1, &err) == 0, "output on: %s", err.msg);
	CHECK_MSG(daq_output_set(dev, 0, &err) == 0, "output off: %s", err.msg);
	req.channel = 9999;
	CHECK(daq_output_configure(dev, &req, &err) < 0);
}

/* The fire command takes effect at the next scan of the running stream. */
static void conf_fire(struct daq_device *dev, const struct conformance_uri *cu)
{
	struct ad_error err = TEST_ERROR;
	struct daq_channel_req ch[CONF_MAX_CHANNELS];
	struct daq_stream_config cfg = { cu->rate_hz, cu->n_channels, ch, 0, 0 };
	uint32_t buf[64 * CONF_MAX_CHANNELS];
	uint64_t total = 0, at = UINT64_MAX;
	long n;

	request_channels(ch, cu->n_channels);
	CHECK_MSG(daq_stream_configure(dev, &cfg, &err) == 0, "configure: %s", err.msg);
	CHECK_MSG(daq_stream_start(dev, &err) == 0, "start: %s", err.msg);
	while (total < 100 && ((n = daq_stream_read(dev, buf, 64, 1000, &err)) > 0 ||
			       n == AD_ERR_AGAIN))
		total += n > 0 ? (uint64_t)n : 0;
	CHECK_INT(total >= 100, 1);
	CHECK_MSG(daq_fire(dev, &at, &err) == 0, "fire: %s", err.msg);
	CHECK_INT(at, total);
	CHECK_INT(daq_stream_stop(dev), 0);
}

/* A load is a finite number of kilograms. */
static void conf_load(struct daq_device *dev, const struct conformance_uri *cu)
{
	struct ad_error err = TEST_ERROR;

	(void)cu;
	CHECK_MSG(daq_sim_set_load_kg(dev, 2.5, &err) == 0, "load: %s", err.msg);
	CHECK_MSG(daq_sim_set_load_kg(dev, 0.0, &err) == 0, "load: %s", err.msg);
	CHECK_INT(daq_sim_set_load_kg(dev, NAN, &err), AD_ERR_RANGE);
	CHECK_INT(daq_sim_set_load_kg(dev, INFINITY, &err), AD_ERR_RANGE);
}

/* Without the capability, every call it guards refuses. */
static void check_unsupported(struct daq_device *dev, unsigned cap)
{
	struct ad_error err = TEST_ERROR;
	struct daq_channel_req ch = { "conf", -1, 0, 0, DAQ_AREF_GROUND };
	struct daq_output_req out = { -1, 0, 0, 0, 0 };
	uint64_t scan;
	double v;

	if (cap & DAQ_CAP_SIM_FIRE)
		CHECK_INT(daq_fire(dev, &scan, &err), AD_ERR_UNSUPPORTED);
	if (cap & DAQ_CAP_SIM_LOAD)
		CHECK_INT(daq_sim_set_load_kg(dev, 1.0, &err), AD_ERR_UNSUPPORTED);
	if (cap & DAQ_CAP_OUTPUT) {
		CHECK_INT(daq_output_configure(dev, &out, &err), AD_ERR_UNSUPPORTED);
		CHECK_INT(daq_output_set(dev, 0, &err), AD_ERR_UNSUPPORTED);
	}
	if (cap & DAQ_CAP_READ_SINGLE)
		CHECK_INT(daq_read_single(dev, &ch, &v, &err), AD_ERR_UNSUPPORTED);
	CHECK(strstr(err.msg, daq_backend(dev)) != NULL);
}

/*
 * Runs check against conformance_uris[idx] (CONFORMANCE_ENV: the
 * environment's URI), on a freshly opened device that has cap (0: none
 * needed); skipped where it has not.
 */
static void conformance(int idx, void (*check)(struct daq_device *, const struct conformance_uri *),
			unsigned cap, const char *cap_name)
{
	struct ad_error err = TEST_ERROR;
	struct conformance_uri cu;
	struct daq_device *dev = NULL;
	char uri[URI_MAX];

	if (idx == CONFORMANCE_ENV) {
		if (!conformance_env(&cu)) {
			if (!test_failed())
				test_skip("AERODAQ_CONFORMANCE_URI is not set (make check-comedi sets it in the VM)");
			return;
		}
	} else {
		cu = conformance_uris[idx];
	}
	cu.uri = expand_into(cu.uri, uri, sizeof(uri));
	CHECK_MSG(daq_open(cu.uri, &dev, &err) == 0, "%s: open: %s", cu.uri, err.msg);
	if (!dev)
		return;
	if (cap && !daq_can(dev, (enum daq_cap)cap)) {
		check_unsupported(dev, cap);
		test_skip("%s has no %s", cu.uri, cap_name);
	} else {
		check(dev, &cu);
	}
	daq_close(dev);
}

#define CONFORMANCE_TESTS(id, idx)                                                      \
	TEST(conformance_##id##_stream) { conformance(idx, conf_stream, 0, NULL); }     \
	TEST(conformance_##id##_describe) { conformance(idx, conf_describe, 0, NULL); } \
	TEST(conformance_##id##_read_single)                                           \
	{                                                                              \
		conformance(idx, conf_read_single, DAQ_CAP_READ_SINGLE, "DAQ_CAP_READ_SINGLE"); \
	}                                                                              \
	TEST(conformance_##id##_output)                                                \
	{                                                                              \
		conformance(idx, conf_output, DAQ_CAP_OUTPUT, "DAQ_CAP_OUTPUT");       \
	}                                                                              \
	TEST(conformance_##id##_fire)                                                  \
	{                                                                              \
		conformance(idx, conf_fire, DAQ_CAP_SIM_FIRE, "DAQ_CAP_SIM_FIRE");     \
	}                                                                              \
	TEST(conformance_##id##_load)                                                  \
	{                                                                              \
		conformance(idx, conf_load, DAQ_CAP_SIM_LOAD, "DAQ_CAP_SIM_LOAD");     \
	}

CONFORMANCE_TESTS(replay_max, REPLAY_MAX)
CONFORMANCE_TESTS(replay_realtime, REPLAY_REALTIME)
CONFORMANCE_TESTS(stand_g80, STAND_G80)
CONFORMANCE_TESTS(stand_f32_12bit, STAND_F32_12BIT)
CONFORMANCE_TESTS(balance, BALANCE)
CONFORMANCE_TESTS(env, CONFORMANCE_ENV)

TEST(unknown_scheme_lists_known)
{
	struct daq_device *dev;
	struct ad_error err = TEST_ERROR;

	CHECK_INT(daq_open("usb:0", &dev, &err), AD_ERR_ARG);
	CHECK(strstr(err.msg, "'usb:0'") && strstr(err.msg, "replay:"));
	CHECK_INT(daq_open("nocolon", &dev, &err), AD_ERR_ARG);
	CHECK_INT(daq_open("", &dev, &err), AD_ERR_ARG);
	CHECK(dev == NULL);
}

TEST(uri_options)
{
	struct daq_uri_opts o;
	struct ad_error err = TEST_ERROR;
	static const char *const known[] = { "motor", "seed", "speed", NULL };
	char path[256];
	const char *q;

	CHECK_INT(daq_uri_parse("motor=a%20b%2Bc.eng&seed=7&&speed=max", &o, &err), 0);
	CHECK_INT(o.n, 3);
	CHECK_STR(daq_uri_opt(&o, "motor"), "a b+c.eng");
	CHECK_STR(daq_uri_opt(&o, "seed"), "7");
	CHECK(daq_uri_opt(&o, "nope") == NULL);
	CHECK_INT(daq_uri_check_known(&o, known, "sim", &err), 0);
	CHECK_INT(daq_uri_parse("seed=1&noise=2", &o, &err), 0);
	CHECK_INT(daq_uri_check_known(&o, known, "sim", &err), AD_ERR_ARG);
	CHECK_STR(err.msg, "sim: unknown device option 'noise' (known: motor, seed, speed)");
	CHECK_INT(daq_uri_parse("seed=1&seed=2", &o, &err), AD_ERR_ARG);
	CHECK(strstr(err.msg, "'seed' given twice") != NULL);
	CHECK_INT(daq_uri_parse("seed", &o, &err), AD_ERR_ARG);
	CHECK(strstr(err.msg, "expected key=value") != NULL);
	CHECK_INT(daq_uri_parse("a=%4", &o, &err), AD_ERR_ARG);
	CHECK(strstr(err.msg, "percent escape") != NULL);
	CHECK_INT(daq_uri_parse("a=%zz", &o, &err), AD_ERR_ARG);
	CHECK_INT(daq_uri_parse("a=%00", &o, &err), AD_ERR_ARG);
	CHECK_INT(daq_uri_parse(NULL, &o, &err), 0);
	CHECK_INT(o.n, 0);
	CHECK_INT(daq_uri_split("runs/my%20run.csv?speed=max", path, sizeof(path), &q, &err), 0);
	CHECK_STR(path, "runs/my run.csv");
	CHECK_STR(q, "speed=max");
	CHECK_INT(daq_uri_split("/dev/comedi0", path, sizeof(path), &q, &err), 0);
	CHECK_STR(q, "");
}

/* The replayed raw counts are exactly the fixture's (generator formula). */
TEST(replay_exact_counts_and_reorder)
{
	struct daq_device *dev;
	struct ad_error err = TEST_ERROR;
	struct daq_channel_req ch[2] = { { "chamber", -1, 1, 0, DAQ_AREF_GROUND },
					 { "thrust", -1, 0, 0, DAQ_AREF_GROUND } };
	struct daq_stream_config cfg = { .rate_hz = 5000, .n_channels = 2, .channels = ch };
	static uint32_t buf[2 * 2000];
	struct daq_channel_info in;
	long n, total = 0;

	CHECK_INT(daq_open(EXPAND("replay:@FIX@/runs/replay-2ch.csv?speed=max"), &dev, &err), 0);
	if (!dev)
		return;
	CHECK_INT(daq_stream_configure(dev, &cfg, &err), 0);
	CHECK_NEAR(daq_rate_hz(dev), 1000, 0);	/* the recording's rate */
	CHECK_INT(daq_channel_info(dev, 0, &in), 0);
	CHECK_INT(in.maxdata, 4095);
	CHECK_NEAR(in.range_max, 5, 0);
	CHECK_INT(daq_channel_info(dev, 1, &in), 0);
	CHECK_INT(in.maxdata, 65535);
	CHECK(in.conv.coef[1] == 20.0 / 65535);
	CHECK_STR(in.range_unit, "V");
	CHECK_INT(daq_stream_start(dev, &err), 0);
	while ((n = daq_stream_read(dev, buf + 2 * total, 2000 - (size_t)total, 0, &err)) > 0)
		total += n;
	CHECK_INT(n, 0);
	CHECK_INT(total, 1500);
	for (long i = 0; i < total; i++)
		if (buf[2 * i] != 2048u + (uint32_t)(i % 200) ||
		    buf[2 * i + 1] != 32768u + (uint32_t)((37 * i) % 4000)) {
			CHECK_MSG(0, "scan %ld: %u %u", i, buf[2 * i], buf[2 * i + 1]);
			break;
		}
	CHECK_INT(daq_fire(dev, NULL, &err), AD_ERR_UNSUPPORTED);
	CHECK(strstr(err.msg, "replay backend") != NULL);
	CHECK_INT(daq_output_configure(dev, &(struct daq_output_req){ -1, 0, 0, 0, 0 }, &err),
		  AD_ERR_UNSUPPORTED);
	CHECK_INT(daq_sim_set_load_kg(dev, 1, &err), AD_ERR_UNSUPPORTED);
	double v;
	CHECK_INT(daq_read_single(dev, ch, &v, &err), AD_ERR_UNSUPPORTED);
	daq_close(dev);
}

TEST(replay_realtime_pacing)
{
	struct daq_device *dev;
	struct ad_error err = TEST_ERROR;
	struct daq_channel_req ch = { "thrust", -1, 0, 0, DAQ_AREF_GROUND };
	struct daq_stream_config cfg = { .rate_hz = 1000, .n_channels = 1, .channels = &ch,
					 .n_scans = 200 };
	uint32_t buf[256];
	long total = 0, n;
	double t0;

	CHECK_INT(daq_open(EXPAND("replay:@FIX@/runs/replay-2ch.csv?speed=realtime"), &dev, &err), 0);
	if (!dev)
		return;
	CHECK_INT(daq_stream_configure(dev, &cfg, &err), 0);
	CHECK_INT(daq_stream_start(dev, &err), 0);
	t0 = ad_now_s();
	/* a zero timeout right after start: nothing is due yet */
	n = daq_stream_read(dev, buf, 256, 0, &err);
	CHECK(n == AD_ERR_AGAIN || n <= 2);
	if (n > 0)
		total += n;
	while ((n = daq_stream_read(dev, buf, 256, 100, &err)) != 0) {
		if (n == AD_ERR_AGAIN)
			continue;
		if (n < 0)
			break;
		total += n;
	}
	double dt = ad_now_s() - t0;
	CHECK_INT(total, 200);
	/* 200 scans at 1 kHz take 0.2 s by the monotonic clock */
	CHECK_MSG(dt >= 0.195 && dt < 1.0, "200 scans took %.3f s", dt);
	daq_close(dev);
}

TEST(replay_errors)
{
	struct daq_device *dev;
	struct ad_error err = TEST_ERROR;
	char uri[4200];

	CHECK_INT(daq_open(EXPAND("replay:@FIX@/foreign/time_s-thrust_n.csv"), &dev, &err),
		  AD_ERR_FORMAT);
	CHECK(strstr(err.msg, "not an aerodaq run file") != NULL);
	CHECK_INT(daq_open(EXPAND("replay:@FIX@/corrupt/runfile/field-count.csv"), &dev, &err),
		  AD_ERR_FORMAT);
	CHECK(strstr(err.msg, "no raw-count columns") != NULL);
	CHECK_INT(daq_open(EXPAND("replay:@FIX@/runs/replay-2ch.csv?speed=warp"), &dev, &err),
		  AD_ERR_ARG);
	CHECK(strstr(err.msg, "'warp'") != NULL);
	CHECK_INT(daq_open(EXPAND("replay:@FIX@/runs/replay-2ch.csv?loop=1"), &dev, &err),
		  AD_ERR_ARG);
	CHECK_STR(err.msg, "replay: unknown device option 'loop' (known: speed)");
	snprintf(uri, sizeof(uri), "replay:%s/none.csv", test_tmpdir());
	CHECK(daq_open(uri, &dev, &err) < 0);
	CHECK(strstr(err.msg, "none.csv") != NULL);
	CHECK_INT(daq_open("replay:", &dev, &err), AD_ERR_ARG);

	/* a raw count above maxdata names the line */
	snprintf(uri, sizeof(uri), "%s/badraw.csv", test_tmpdir());
	FILE *f = fopen(uri, "w");
	fprintf(f, "# aerodaq-run: 1\n# rate_hz: 100\n# channel.x.quantity: voltage\n"
		   "# channel.x.unit: V\n# channel.x.column: x_v\n# channel.x.raw_column: x_raw\n"
		   "# channel.x.maxdata: 4095\n# channel.x.range_min: 0\n# channel.x.range_max: 5\n"
		   "time_s,x_v,x_raw\n0.00,0.0,0\n0.01,5.0,4096\n# status: complete\n");
	fclose(f);
	char u2[4300];
	snprintf(u2, sizeof(u2), "replay:%s", uri);
	CHECK_INT(daq_open(u2, &dev, &err), AD_ERR_FORMAT);
	CHECK_MSG(strstr(err.msg, "badraw.csv:12: raw count 4096") != NULL, "%s", err.msg);
}
