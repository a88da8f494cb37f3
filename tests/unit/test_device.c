/*
 * Device interface: the same conformance body runs against every URI in
 * conformance_uris[] (STYLE.md §6), plus URI parsing and replay specifics.
 * With AERODAQ_CONFORMANCE_URI set (the check-comedi guest sets it to
 * comedi:/dev/comedi0, scripts/vm/guest-tests.sh) the body runs against
 * that device alone, with the capabilities board_profiles[] gives its
 * board: `test_device conformance_all_uris`.
 */
#include "tests/test.h"

#include <stdint.h>
#include <stdlib.h>

#include "common/util.h"
#include "daq/backend.h"
#include "daq/device.h"

/*
 * What a device does besides streaming, checked capability by capability:
 * one it has must work, one it lacks must be refused with a message.
 */
enum {
	CAP_FIRE = 1 << 0,	/* daq_fire: the simulated launch controller */
	CAP_OUT_DIO = 1 << 1,	/* an igniter output on a digital line */
	CAP_OUT_AO = 1 << 2,	/* an igniter output on an analog output */
	CAP_READ_SINGLE = 1 << 3,	/* one software-timed reading */
	CAP_LOAD = 1 << 4,	/* daq_sim_set_load_kg */
	/* a single reading of AI channel n returns the volts last written to
	 * AO channel n: the output is read back (comedi_test's loopback) */
	CAP_AO_LOOPBACK = 1 << 5,
};
#define CAP_SIM_STAND (CAP_FIRE | CAP_OUT_DIO | CAP_OUT_AO | CAP_READ_SINGLE | CAP_LOAD)

/*
 * ---- The URIs the conformance body runs against ----------------------
 * "@FIX@" is replaced by the fixtures directory. Each backend's engineer
 * adds its URIs here (counted acquisitions must end by themselves):
 *   stand:  { "sim:stand?motor=@FIX@/motors/...&seed=1&speed=max", N, RATE, CAPS },
 *   comedi: a board in board_profiles[], run in the VM (scripts/check-comedi.sh).
 */
struct conformance_uri {
	const char *uri;
	size_t n_channels;	/* channels to configure: 0 .. n-1 */
	double rate_hz;		/* rate to ask for */
	unsigned caps;		/* CAP_* */
};

static const struct conformance_uri conformance_uris[] = {
	{ "replay:@FIX@/runs/replay-2ch.csv?speed=max", 2, 1000, 0 },
	{ "replay:@FIX@/runs/replay-2ch.csv", 1, 1000, 0 },	/* real time, one channel */
	{ "sim:stand?motor=@FIX@/motors/AeroTech_G80T.eng&seed=1&speed=max", 2, 5000, CAP_SIM_STAND },
	{ "sim:stand?motor=@FIX@/motors/AeroTech_F32T.eng&seed=2&bits=12&speed=max", 1, 1000,
	  CAP_SIM_STAND },
	{ "sim:balance?airspeed_mps=15&seed=2&speed=max", 3, 1000, CAP_READ_SINGLE },
};

/*
 * Boards met through AERODAQ_CONFORMANCE_URI, by the name the device
 * reports. comedi_test (the kernel's drivers/comedi/drivers/comedi_test.c;
 * docs/hardware.md §6): an 8-channel AI subdevice that streams and an
 * 8-channel AO subdevice whose values AI single readings return; no DIO.
 */
struct board_profile {
	const char *board;
	size_t n_channels;
	double rate_hz;
	unsigned caps;
};

static const struct board_profile board_profiles[] = {
	{ "comedi_test", 3, 1000, CAP_OUT_AO | CAP_READ_SINGLE | CAP_AO_LOOPBACK },
};
/* ----------------------------------------------------------------------- */

static const char *expand(const char *uri)
{
	static char buf[8192];
	const char *at = strstr(uri, "@FIX@");
	char fix[2048];

	ad_strlcpy(fix, test_fixture(""), sizeof(fix));
	if (fix[0] && fix[strlen(fix) - 1] == '/')
		fix[strlen(fix) - 1] = '\0';
	if (!at)
		return uri;
	snprintf(buf, sizeof(buf), "%.*s%s%s", (int)(at - uri), uri, fix, at + 5);
	return buf;
}

/* A capability the device lacks: refused, with a message. */
static void check_refused(int rc, const struct ad_error *err, const char *uri, const char *what)
{
	CHECK_MSG(rc < 0, "%s: %s accepted, but the device should not have it", uri, what);
	CHECK_MSG(rc >= 0 || err->msg[0], "%s: %s refused without a message", uri, what);
}

/* Volts within one LSB of a 16-bit +-10 V range (comedi_test's range 0). */
#define LOOPBACK_TOL_V (1.01 * 20.0 / 65535)
#define LOOPBACK_ON_V 3.25

/* The igniter output of one kind (DIO or AO): configured low, on, off. */
static void check_output(struct daq_device *dev, const char *uri, unsigned caps, int analog)
{
	struct ad_error err = { 0 };
	struct daq_output_req req = { -1, 0, analog, LOOPBACK_ON_V, 0 };
	struct daq_channel_req ai0 = { "conf", -1, 0, 0, DAQ_AREF_GROUND };
	const char *what = analog ? "an analog igniter output" : "a digital igniter output";
	double v = NAN;
	int rc = daq_output_configure(dev, &req, &err);

	if (!(caps & (analog ? CAP_OUT_AO : CAP_OUT_DIO))) {
		check_refused(rc, &err, uri, what);
		/* not the device's key table: the message names the rig key or the backend */
		CHECK_MSG(rc == AD_ERR_UNSUPPORTED || strstr(err.msg, "[igniter] output"),
			  "%s: %s refused with '%s'", uri, what, err.msg);
		return;
	}
	CHECK_MSG(rc == 0, "%s: %s: configure: %s", uri, what, err.msg);
	if (analog && (caps & CAP_AO_LOOPBACK)) {	/* configured means low */
		CHECK_INT(daq_read_single(dev, &ai0, &v, &err), 0);
		CHECK_NEAR(v, 0.0, LOOPBACK_TOL_V);
	}
	CHECK_MSG(daq_output_set(dev, 1, &err) == 0, "%s: %s: on: %s", uri, what, err.msg);
	if (analog && (caps & CAP_AO_LOOPBACK)) {
		CHECK_INT(daq_read_single(dev, &ai0, &v, &err), 0);
		CHECK_NEAR(v, LOOPBACK_ON_V, LOOPBACK_TOL_V);
	}
	CHECK_MSG(daq_output_set(dev, 0, &err) == 0, "%s: %s: off: %s", uri, what, err.msg);
	if (analog && (caps & CAP_AO_LOOPBACK)) {
		CHECK_INT(daq_read_single(dev, &ai0, &v, &err), 0);
		CHECK_NEAR(v, 0.0, LOOPBACK_TOL_V);
	}
}

/*
 * Everything but the stream, once it has stopped (a board's AI subdevice
 * gives no single reading while it streams). range0 is channel 0's range.
 */
static void conformance_caps(struct daq_device *dev, const char *uri, unsigned caps,
			     const struct daq_channel_info *range0)
{
	struct ad_error err = { 0 };
	struct daq_channel_req ai0 = { "conf", -1, 0, 0, DAQ_AREF_GROUND };
	double v = NAN;
	uint64_t at = 0;
	int rc;

	/* an output set before it was configured is refused, whatever the device */
	CHECK_MSG(daq_output_set(dev, 1, &err) < 0, "%s: output set before configure", uri);

	rc = daq_read_single(dev, &ai0, &v, &err);
	if (caps & CAP_READ_SINGLE) {
		CHECK_MSG(rc == 0, "%s: single reading: %s", uri, err.msg);
		CHECK_MSG(v >= range0->range_min && v <= range0->range_max,
			  "%s: single reading %g outside the range %g..%g", uri, v,
			  range0->range_min, range0->range_max);
		ai0.channel = 9999;
		ai0.name = "bogus";
		CHECK(daq_read_single(dev, &ai0, &v, &err) < 0);
		CHECK_MSG(strstr(err.msg, "bogus") != NULL, "%s: bad-channel message '%s' lacks the name",
			  uri, err.msg);
	} else {
		check_refused(rc, &err, uri, "a single reading");
		CHECK_INT(rc, AD_ERR_UNSUPPORTED);
	}

	/* before the outputs: on a stand an output's rising edge lights the motor too */
	rc = daq_fire(dev, &at, &err);
	if (caps & CAP_FIRE)
		CHECK_MSG(rc == 0, "%s: fire: %s", uri, err.msg);
	else {
		check_refused(rc, &err, uri, "the fire command");
		CHECK_INT(rc, AD_ERR_UNSUPPORTED);
	}
	check_output(dev, uri, caps, 0);
	check_output(dev, uri, caps, 1);

	rc = daq_sim_set_load_kg(dev, 1.0, &err);
	if (caps & CAP_LOAD)
		CHECK_MSG(rc == 0, "%s: static load: %s", uri, err.msg);
	else {
		check_refused(rc, &err, uri, "a static load");
		CHECK_INT(rc, AD_ERR_UNSUPPORTED);
	}
}

/*
 * daq_close drives a configured output low (device.c's safety rule),
 * seen through the loopback by the next user of the board.
 */
static void check_close_drives_low(const char *uri)
{
	struct daq_device *dev = NULL;
	struct ad_error err = { 0 };
	struct daq_output_req req = { -1, 0, 1, LOOPBACK_ON_V, 0 };
	struct daq_channel_req ai0 = { "conf", -1, 0, 0, DAQ_AREF_GROUND };
	double v = NAN;

	CHECK_MSG(daq_open(uri, &dev, &err) == 0, "%s: open: %s", uri, err.msg);
	if (!dev)
		return;
	CHECK_INT(daq_output_configure(dev, &req, &err), 0);
	CHECK_INT(daq_output_set(dev, 1, &err), 0);
	CHECK_INT(daq_read_single(dev, &ai0, &v, &err), 0);
	CHECK_NEAR(v, LOOPBACK_ON_V, LOOPBACK_TOL_V);
	daq_close(dev);	/* with the output on */
	dev = NULL;
	CHECK_MSG(daq_open(uri, &dev, &err) == 0, "%s: reopen: %s", uri, err.msg);
	if (!dev)
		return;
	CHECK_INT(daq_read_single(dev, &ai0, &v, &err), 0);
	CHECK_MSG(fabs(v) <= LOOPBACK_TOL_V, "%s: the output reads %g V after daq_close", uri, v);
	daq_close(dev);
}

static void conformance(const struct conformance_uri *cu)
{
	const char *uri = expand(cu->uri);
	struct daq_device *dev = NULL;
	struct ad_error err = { 0 };
	struct daq_channel_req ch[16];
	struct daq_stream_config cfg = { 0 };
	const uint64_t want_scans = 300;
	struct daq_channel_info range0 = { 0 };
	uint32_t *buf;
	uint64_t total = 0;
	long n;
	int reads = 0;

	CHECK_MSG(daq_open(uri, &dev, &err) == 0, "%s: open: %s", uri, err.msg);
	if (!dev)
		return;
	CHECK(daq_backend(dev) && daq_backend(dev)[0]);
	CHECK(daq_board_name(dev) && daq_board_name(dev)[0]);
	CHECK_STR(daq_uri(dev), uri);

	for (size_t i = 0; i < cu->n_channels; i++)
		ch[i] = (struct daq_channel_req){ "conf", -1, (int)i, 0, DAQ_AREF_GROUND };
	cfg.channels = ch;
	cfg.n_channels = cu->n_channels;
	cfg.n_scans = want_scans;

	/* errors first: nothing may be left half configured */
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
	ch[0] = (struct daq_channel_req){ "conf", -1, 0, 0, DAQ_AREF_GROUND };

	CHECK_MSG(daq_stream_configure(dev, &cfg, &err) == 0, "%s: configure: %s", uri, err.msg);
	CHECK(daq_rate_hz(dev) > 0);
	CHECK_INT(daq_n_channels(dev), cu->n_channels);
	for (size_t i = 0; i < cu->n_channels; i++) {
		struct daq_channel_info in;
		CHECK_INT(daq_channel_info(dev, i, &in), 0);
		CHECK(in.maxdata > 0);
		CHECK(in.range_min < in.range_max);
		/* the conversion maps the raw span onto the range (within 1 %) */
		double lo = daq_raw_to_range(&in.conv, 0), hi = daq_raw_to_range(&in.conv, in.maxdata);
		double span = in.range_max - in.range_min;
		CHECK_NEAR(lo, in.range_min, 0.01 * span);
		CHECK_NEAR(hi, in.range_max, 0.01 * span);
		CHECK(in.conv_source[0] != '\0');
		if (i == 0)
			range0 = in;
	}
	{
		struct daq_channel_info in;
		CHECK_INT(daq_channel_info(dev, cu->n_channels, &in), AD_ERR_ARG);
	}
	CHECK_INT(daq_stream_read(dev, (uint32_t[16]){ 0 }, 1, 0, &err), AD_ERR_ARG); /* not started */

	CHECK_MSG(daq_stream_start(dev, &err) == 0, "%s: start: %s", uri, err.msg);
	buf = malloc(64 * cu->n_channels * sizeof(uint32_t));
	for (;;) {
		n = daq_stream_read(dev, buf, 64, 1000, &err);
		if (n == AD_ERR_AGAIN)
			continue;
		if (n <= 0)
			break;
		reads++;
		CHECK(n <= 64);
		for (long s = 0; s < n; s++)
			for (size_t c = 0; c < cu->n_channels; c++) {
				struct daq_channel_info in;
				daq_channel_info(dev, c, &in);
				if (buf[s * cu->n_channels + c] > in.maxdata) {
					CHECK_MSG(0, "raw %u above maxdata %u",
						  buf[s * cu->n_channels + c], in.maxdata);
					s = n;
					break;
				}
			}
		total += (uint64_t)n;
		if (total > want_scans)
			break;
	}
	CHECK_MSG(n == 0, "%s: read ended with %ld (%s)", uri, n, err.msg);
	CHECK_INT(total, want_scans);
	CHECK(reads >= (int)(want_scans / 64));
	CHECK_INT(daq_stream_read(dev, buf, 64, 0, &err), 0);	/* stays ended */
	CHECK_INT(daq_stream_stop(dev), 0);
	CHECK_INT(daq_stream_stop(dev), 0);	/* twice is safe */
	free(buf);
	conformance_caps(dev, uri, cu->caps, &range0);
	daq_close(dev);
	if (cu->caps & CAP_AO_LOOPBACK)
		check_close_drives_low(uri);
}

/* The capabilities, in words, for the line the VM prints. */
static void print_caps(const char *uri, const char *board, unsigned caps)
{
	static const struct { unsigned cap; const char *name; } names[] = {
		{ CAP_FIRE, "fire" }, { CAP_OUT_DIO, "dio output" }, { CAP_OUT_AO, "ao output" },
		{ CAP_READ_SINGLE, "single reading" }, { CAP_LOAD, "static load" },
		{ CAP_AO_LOOPBACK, "ao loopback (read back; low after close)" },
	};
	printf("  %s: board %s; has:", uri, board);
	for (size_t i = 0; i < AD_ARRAY_SIZE(names); i++)
		if (caps & names[i].cap)
			printf(" %s,", names[i].name);
	printf(" refuses:");
	for (size_t i = 0; i < AD_ARRAY_SIZE(names); i++)
		if (!(caps & names[i].cap) && names[i].cap != CAP_AO_LOOPBACK)
			printf(" %s,", names[i].name);
	printf(" streams\n");
}

/* AERODAQ_CONFORMANCE_URI: that device alone, its board's profile. */
static void conformance_env(const char *uri)
{
	struct daq_device *dev = NULL;
	struct ad_error err = { 0 };
	char board[160];

	CHECK_MSG(daq_open(uri, &dev, &err) == 0, "%s: open: %s", uri, err.msg);
	if (!dev)
		return;
	ad_strlcpy(board, daq_board_name(dev), sizeof(board));
	daq_close(dev);
	for (size_t i = 0; i < AD_ARRAY_SIZE(board_profiles); i++) {
		const struct board_profile *bp = &board_profiles[i];
		if (strcmp(bp->board, board) != 0)
			continue;
		struct conformance_uri cu = { uri, bp->n_channels, bp->rate_hz, bp->caps };
		print_caps(uri, board, bp->caps);
		conformance(&cu);
		return;
	}
	CHECK_MSG(0, "%s: board '%s' has no entry in board_profiles[] (tests/unit/test_device.c)",
		  uri, board);
}

TEST(conformance_all_uris)
{
	const char *env = getenv("AERODAQ_CONFORMANCE_URI");
	if (env && *env) {
		conformance_env(env);
		return;
	}
	for (size_t i = 0; i < AD_ARRAY_SIZE(conformance_uris); i++)
		conformance(&conformance_uris[i]);
}

TEST(unknown_scheme_lists_known)
{
	struct daq_device *dev;
	struct ad_error err = { 0 };

	CHECK_INT(daq_open("usb:0", &dev, &err), AD_ERR_ARG);
	CHECK(strstr(err.msg, "'usb:0'") && strstr(err.msg, "replay:"));
	CHECK_INT(daq_open("nocolon", &dev, &err), AD_ERR_ARG);
	CHECK_INT(daq_open("", &dev, &err), AD_ERR_ARG);
	CHECK(dev == NULL);
}

TEST(uri_options)
{
	struct daq_uri_opts o;
	struct ad_error err = { 0 };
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
	struct ad_error err = { 0 };
	struct daq_channel_req ch[2] = { { "chamber", -1, 1, 0, DAQ_AREF_GROUND },
					 { "thrust", -1, 0, 0, DAQ_AREF_GROUND } };
	struct daq_stream_config cfg = { .rate_hz = 5000, .n_channels = 2, .channels = ch };
	static uint32_t buf[2 * 2000];
	struct daq_channel_info in;
	long n, total = 0;

	CHECK_INT(daq_open(expand("replay:@FIX@/runs/replay-2ch.csv?speed=max"), &dev, &err), 0);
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
	struct ad_error err = { 0 };
	struct daq_channel_req ch = { "thrust", -1, 0, 0, DAQ_AREF_GROUND };
	struct daq_stream_config cfg = { .rate_hz = 1000, .n_channels = 1, .channels = &ch,
					 .n_scans = 200 };
	uint32_t buf[256];
	long total = 0, n;
	double t0;

	CHECK_INT(daq_open(expand("replay:@FIX@/runs/replay-2ch.csv?speed=realtime"), &dev, &err), 0);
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
	struct ad_error err = { 0 };
	char uri[4200];

	CHECK_INT(daq_open(expand("replay:@FIX@/foreign/time_s-thrust_n.csv"), &dev, &err),
		  AD_ERR_FORMAT);
	CHECK(strstr(err.msg, "not an aerodaq run file") != NULL);
	CHECK_INT(daq_open(expand("replay:@FIX@/corrupt/runfile/field-count.csv"), &dev, &err),
		  AD_ERR_FORMAT);
	CHECK(strstr(err.msg, "no raw-count columns") != NULL);
	CHECK_INT(daq_open(expand("replay:@FIX@/runs/replay-2ch.csv?speed=warp"), &dev, &err),
		  AD_ERR_ARG);
	CHECK(strstr(err.msg, "'warp'") != NULL);
	CHECK_INT(daq_open(expand("replay:@FIX@/runs/replay-2ch.csv?loop=1"), &dev, &err),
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
