/*
 * cmd_devices.c - `aerodaq devices [URI] [--json]`: what a device offers,
 * so that a user can write a rig file (board, driver, subdevices,
 * channels, ranges, maxdata, streaming limits). Without a URI it lists the
 * comedi nodes present. On sim: and replay: URIs it describes those
 * through the device interface (channels probed one by one).
 *
 * Two more modes, documented in the man page:
 *   --read SUB/CHAN[/RANGE]  one software-timed reading in range units
 *   [--watch SECONDS]        (checking wiring; repeated with --watch; the
 *                            VM test reads the igniter's AO value back)
 *   --read-bench CH,RATE,S   the benchmark ceiling: a bare comedi read
 *                            loop of CH channels at RATE Hz for S s
 */
#include <dirent.h>
#include <signal.h>
#include <stddef.h>
#include <time.h>
#include <stdlib.h>
#include <string.h>

#include <cJSON.h>

#include "analysis/cmd/cli.h"
#include "common/log.h"
#include "common/util.h"
#include "daq/comedi.h"
#include "daq/device.h"

/* Channels probed on a sim/replay device (rigs allow no more). */
#define DEVICES_PROBE_CHANNELS 16

int cmd_devices(int argc, char **argv);

struct devices_cli {
	int json, verbose;
	struct { int given; long v[3]; } read;	/* --read SUB/CHAN[/RANGE] */
	struct { int given; double ch, rate_hz, secs; } bench;	/* --read-bench */
	double watch_s;
};

/* "SUBDEVICE/CHANNEL[/RANGE]", each 0..65535 */
static int parse_read(const char *value, void *target, char *expected, size_t size)
{
	struct devices_cli *c = target;
	char *copy = ad_strdup(value), *save = NULL;
	int n = 0, bad = !copy;

	c->read.v[2] = 0;
	for (char *tok = copy ? strtok_r(copy, "/", &save) : NULL; tok && !bad;
	     tok = strtok_r(NULL, "/", &save), n++)
		bad = n >= 3 || ad_parse_long(tok, &c->read.v[n]) < 0 || c->read.v[n] < 0 ||
		      c->read.v[n] > 65535;
	free(copy);
	if (bad || n < 2) {
		snprintf(expected, size, "SUBDEVICE/CHANNEL[/RANGE]");
		return -1;
	}
	c->read.given = 1;
	return 0;
}

/* "CHANNELS,RATE_HZ,SECONDS" */
static int parse_bench(const char *value, void *target, char *expected, size_t size)
{
	struct devices_cli *c = target;
	char *copy = ad_strdup(value), *save = NULL;
	char *a = copy ? strtok_r(copy, ",", &save) : NULL, *b = a ? strtok_r(NULL, ",", &save) : NULL,
	     *d = b ? strtok_r(NULL, ",", &save) : NULL;
	int bad = !d || ad_parse_double(a, &c->bench.ch) < 0 || ad_parse_double(b, &c->bench.rate_hz) < 0 ||
		  ad_parse_double(d, &c->bench.secs) < 0 || c->bench.ch < 1 || c->bench.ch > 64 ||
		  c->bench.rate_hz <= 0 || c->bench.secs <= 0;

	free(copy);
	if (bad) {
		snprintf(expected, size, "CHANNELS,RATE_HZ,SECONDS");
		return -1;
	}
	c->bench.given = 1;
	return 0;
}

static const struct cli_opt devices_opts[] = {
	{ .name = "json", .type = CLI_FLAG, .off = offsetof(struct devices_cli, json),
	  .help = "one JSON object on stdout" },
	{ .name = "read", .type = CLI_CUSTOM, .off = 0, .parse = parse_read, .arg = "S/C[/R]",
	  .help = "one reading of subdevice S channel C (range R, default 0) in range units (V)" },
	{ .name = "watch-s", .type = CLI_NUMBER, .unit = "s", .min = 0.001, .max = 3600,
	  .off = offsetof(struct devices_cli, watch_s), .arg = "S",
	  .help = "with --read: a reading every S seconds until Ctrl-C",
	  .alias = { { "watch" } } },
	{ .name = "read-bench", .type = CLI_CUSTOM, .off = 0, .parse = parse_bench,
	  .arg = "CH,RATE,SECONDS",
	  .help = "benchmark: bare comedi read loop of CH channels at RATE Hz (no conversion, no file)" },
	{ .name = "verbose", .short_name = 'v', .type = CLI_FLAG,
	  .off = offsetof(struct devices_cli, verbose), .help = "more messages" },
};

static const struct cli_spec spec_devices = {
	.name = "devices",
	.usage = "devices [URI] [--json]\n"
		 "devices URI --read SUB/CHAN[/RANGE] [--watch-s S]\n"
		 "devices comedi:/dev/comediN --read-bench CH,RATE,SECONDS",
	.about = "Describes a data-acquisition device so that you can write a rig file:\n"
		 "board, driver, subdevices, channels, ranges, maxdata and streaming limits.\n"
		 "Without URI, lists the comedi devices (/dev/comedi*) present.\n"
		 "URI: comedi:/dev/comediN, sim:stand, sim:balance, replay:FILE\n",
	.epilog = "Examples:\n"
		  "  aerodaq devices\n"
		  "  aerodaq devices comedi:/dev/comedi0\n"
		  "  aerodaq devices comedi:/dev/comedi0 --read 0/3\n",
	.args = "[URI]", .max_args = 1,
	.opts = CLI_TABLE(devices_opts),
};

/* ---- text rendering of the comedi description ------------------------ */

static double num(const cJSON *o, const char *k)
{
	const cJSON *v = cJSON_GetObjectItemCaseSensitive(o, k);
	return cJSON_IsNumber(v) ? v->valuedouble : 0.0;
}

static const char *str(const cJSON *o, const char *k)
{
	const cJSON *v = cJSON_GetObjectItemCaseSensitive(o, k);
	return cJSON_IsString(v) ? v->valuestring : "";
}

static void print_list(const cJSON *arr)
{
	const cJSON *e;
	int first = 1;
	cJSON_ArrayForEach(e, arr) {
		printf("%s%s", first ? "" : ", ", cJSON_IsString(e) ? e->valuestring : "?");
		first = 0;
	}
	if (first)
		printf("-");
}

static void print_comedi(const cJSON *d)
{
	const cJSON *subs = cJSON_GetObjectItemCaseSensitive(d, "subdevices");
	const cJSON *s;
	int ai_stream = -1;
	printf("comedi:%s\n  board: %s\n  driver: %s (comedi %s)\n", str(d, "path"),
	       str(d, "board"), str(d, "driver"), str(d, "version"));
	printf("  subdevices: %d\n", cJSON_GetArraySize(subs));
	cJSON_ArrayForEach(s, subs) {
		int idx = (int)num(s, "index");
		const char *type = str(s, "type");
		printf("  subdevice %d: %s, %d channels", idx, type, (int)num(s, "n_channels"));
		if (!cJSON_GetObjectItemCaseSensitive(s, "maxdata")) {
			printf("\n");
			continue;
		}
		printf(", maxdata %.0f (%s)%s\n", num(s, "maxdata"),
		       num(s, "sample_bytes") == 4 ? "lsampl_t, 32-bit samples"
						   : "sampl_t, 16-bit samples",
		       cJSON_IsTrue(cJSON_GetObjectItemCaseSensitive(s, "maxdata_per_channel"))
			       ? ", per channel" : "");
		printf("    flags: ");
		print_list(cJSON_GetObjectItemCaseSensitive(s, "flags"));
		printf("\n    aref: ");
		print_list(cJSON_GetObjectItemCaseSensitive(s, "aref"));
		printf("\n    ranges%s:", cJSON_IsTrue(cJSON_GetObjectItemCaseSensitive(
					     s, "ranges_per_channel")) ? " (channel 0's)" : "");
		const cJSON *r;
		cJSON_ArrayForEach(r, cJSON_GetObjectItemCaseSensitive(s, "ranges"))
			printf("  %d: %g..%g %s", (int)num(r, "index"), num(r, "min"), num(r, "max"),
			       str(r, "unit"));
		printf("\n");
		const cJSON *st = cJSON_GetObjectItemCaseSensitive(s, "streaming");
		if (st) {
			int rd = cJSON_IsTrue(cJSON_GetObjectItemCaseSensitive(st, "read"));
			printf("    streaming: %s%s%s\n", rd ? "input" : "",
			       rd && cJSON_IsTrue(cJSON_GetObjectItemCaseSensitive(st, "write"))
				       ? " and " : "",
			       cJSON_IsTrue(cJSON_GetObjectItemCaseSensitive(st, "write")) ? "output"
											   : "");
			if (num(st, "min_scan_period_ns_1ch") > 0)
				printf("    fastest scan: %.0f ns (%.6g Hz) with 1 channel, %.0f ns "
				       "(%.6g Hz) with all %d\n",
				       num(st, "min_scan_period_ns_1ch"), num(st, "max_rate_hz_1ch"),
				       num(st, "min_scan_period_ns_all"), num(st, "max_rate_hz_all"),
				       (int)num(s, "n_channels"));
			printf("    kernel buffer: %.0f KiB (max %.0f KiB)\n",
			       num(st, "buffer_bytes") / 1024, num(st, "max_buffer_bytes") / 1024);
			if (rd && ai_stream < 0 && strcmp(type, "ai") == 0)
				ai_stream = idx;
		}
	}
	if (ai_stream >= 0) {
		cJSON_ArrayForEach(s, subs)
			if ((int)num(s, "index") == ai_stream)
				break;
		printf("\nRig file: device = comedi:%s\n  [channel NAME]  subdevice = %d  "
		       "channel = 0..%d  range = 0..%d  aref = ",
		       str(d, "path"), ai_stream, (int)num(s, "n_channels") - 1,
		       cJSON_GetArraySize(cJSON_GetObjectItemCaseSensitive(s, "ranges")) - 1);
		print_list(cJSON_GetObjectItemCaseSensitive(s, "aref"));
		printf("\n");
	}
}

/* ---- sim / replay through the device interface ----------------------- */

static cJSON *describe_generic(const char *uri, struct ad_error *err)
{
	struct daq_device *dev;
	if (daq_open(uri, &dev, err) < 0)
		return NULL;
	cJSON *root = cJSON_CreateObject();
	cJSON_AddStringToObject(root, "uri", daq_uri(dev));
	cJSON_AddStringToObject(root, "backend", daq_backend(dev));
	cJSON_AddStringToObject(root, "board", daq_board_name(dev));
	cJSON *chans = cJSON_AddArrayToObject(root, "channels");
	for (int c = 0; c < DEVICES_PROBE_CHANNELS; c++) {
		struct daq_channel_req req = { "probe", -1, c, 0, DAQ_AREF_GROUND };
		struct daq_stream_config cfg = { 1000.0, 1, &req, 1, 0 };
		struct daq_channel_info info;
		struct ad_error e2 = CLI_ERROR;
		if (daq_stream_configure(dev, &cfg, &e2) < 0 || daq_channel_info(dev, 0, &info) < 0)
			break;
		cJSON *o = cJSON_CreateObject();
		cJSON_AddNumberToObject(o, "channel", c);
		cJSON_AddNumberToObject(o, "maxdata", info.maxdata);
		cJSON_AddNumberToObject(o, "range_min", info.range_min);
		cJSON_AddNumberToObject(o, "range_max", info.range_max);
		cJSON_AddStringToObject(o, "unit", info.range_unit);
		cJSON_AddStringToObject(o, "conversion", info.conv_source);
		cJSON_AddItemToArray(chans, o);
	}
	daq_close(dev);
	return root;
}

static void print_generic(const cJSON *d)
{
	const cJSON *c;
	printf("%s\n  backend: %s\n  board: %s\n", str(d, "uri"), str(d, "backend"),
	       str(d, "board"));
	cJSON_ArrayForEach(c, cJSON_GetObjectItemCaseSensitive(d, "channels"))
		printf("  channel %d: maxdata %.0f, range %g..%g %s, %s conversion\n",
		       (int)num(c, "channel"), num(c, "maxdata"), num(c, "range_min"),
		       num(c, "range_max"), str(c, "unit"), str(c, "conversion"));
}

/* ---- list of comedi nodes -------------------------------------------- */

static int node_cmp(const void *a, const void *b)
{
	return strcmp(*(char *const *)a, *(char *const *)b);
}

static cJSON *list_nodes(void)
{
	cJSON *root = cJSON_CreateObject();
	cJSON *arr = cJSON_AddArrayToObject(root, "devices");
	DIR *d = opendir("/dev");
	char *names[64];
	size_t n = 0;
	struct dirent *e;
	while (d && (e = readdir(d)) && n < AD_ARRAY_SIZE(names))
		if (strncmp(e->d_name, "comedi", 6) == 0 && strchr(e->d_name, '_') == NULL)
			names[n++] = ad_strdup(e->d_name);
	if (d)
		closedir(d);
	qsort(names, n, sizeof(names[0]), node_cmp);
	for (size_t i = 0; i < n; i++) {
		char path[300];
		cJSON *desc = NULL, *o = cJSON_CreateObject();
		struct ad_error err = CLI_ERROR;
		snprintf(path, sizeof(path), "/dev/%s", names[i]);
		cJSON_AddStringToObject(o, "uri", path);
		if (daq_comedi_describe(path, &desc, &err) == 0) {
			cJSON_AddStringToObject(o, "board", str(desc, "board"));
			cJSON_AddStringToObject(o, "driver", str(desc, "driver"));
			cJSON_Delete(desc);
		} else {
			cJSON_AddStringToObject(o, "error", err.msg);
		}
		cJSON_AddItemToArray(arr, o);
		free(names[i]);
	}
	return root;
}

static void print_nodes(const cJSON *d)
{
	const cJSON *o;
	int any = 0;
	cJSON_ArrayForEach(o, cJSON_GetObjectItemCaseSensitive(d, "devices")) {
		const char *e = str(o, "error");
		if (*e)
			printf("comedi:%s  (%s)\n", str(o, "uri"), e);
		else
			printf("comedi:%s  board %s, driver %s\n", str(o, "uri"), str(o, "board"),
			       str(o, "driver"));
		any = 1;
	}
	if (!any)
		printf("no comedi devices (/dev/comedi*): load the board's driver "
		       "(docs/hardware.md)\n");
	printf("simulated: sim:stand  sim:balance   replay: replay:FILE\n");
}

/* ---- --read and --read-bench ---------------------------------------- */

static volatile sig_atomic_t watch_stop;

static void on_watch_signal(int sig)
{
	(void)sig;
	watch_stop = 1;
}

/*
 * --watch: a reading every interval_s until Ctrl-C or SIGTERM (or the
 * reader of stdout goes away), one line each, flushed at once: watch a
 * wire while you work on it. The VM test samples the igniter output so.
 */
static int watch_loop(struct daq_device *dev, const struct daq_channel_req *req,
		      double interval_s)
{
	static const int sigs[] = { SIGINT, SIGTERM };
	struct ad_error err = CLI_ERROR;

	cli_catch_signals(on_watch_signal, sigs, AD_ARRAY_SIZE(sigs));
	signal(SIGPIPE, SIG_IGN);
	int rc = 0;
	while (!watch_stop) {
		double val;
		rc = daq_read_single(dev, req, &val, &err);
		if (rc < 0)
			break;
		if (printf("%.6f\n", val) < 0 || fflush(stdout) != 0)
			break;
		struct timespec ts = { (time_t)interval_s,
				       (long)((interval_s - (double)(time_t)interval_s) * 1e9) };
		nanosleep(&ts, NULL);
	}
	daq_close(dev);
	if (rc < 0)
		return cli_fail_err(&err);
	return 0;
}

static int do_read(const char *uri, const struct devices_cli *c)
{
	struct ad_error err = CLI_ERROR;
	struct daq_device *dev;
	if (daq_open(uri, &dev, &err) < 0)
		return cli_fail_err(&err);
	struct daq_channel_req req = { NULL, (int)c->read.v[0], (int)c->read.v[1],
				       (int)c->read.v[2], DAQ_AREF_GROUND };
	double val;
	if (c->watch_s > 0)
		return watch_loop(dev, &req, c->watch_s);
	int rc = daq_read_single(dev, &req, &val, &err);
	daq_close(dev);
	if (rc < 0)
		return cli_fail_err(&err);
	if (c->json) {
		cJSON *o = cJSON_CreateObject();
		cJSON_AddNumberToObject(o, "subdevice", (double)c->read.v[0]);
		cJSON_AddNumberToObject(o, "channel", (double)c->read.v[1]);
		cJSON_AddNumberToObject(o, "range", (double)c->read.v[2]);
		cJSON_AddNumberToObject(o, "value", val);
		return cli_json_print(o, 0);
	}
	printf("%.6f\n", val);
	return 0;
}

static int do_bench(const char *uri, const struct devices_cli *c)
{
	double ch = c->bench.ch, rate = c->bench.rate_hz, secs = c->bench.secs;
	int json = c->json;

	if (strncmp(uri, "comedi:", 7) != 0)
		return cli_usage("--read-bench needs a comedi: URI");
	struct ad_error err = CLI_ERROR;
	uint64_t got = 0;
	int overrun = 0;
	double actual = 0;
	uint64_t want = (uint64_t)(rate * secs + 0.5);
	double t0 = ad_now_s();
	if (daq_comedi_bare_read(uri + 7, (unsigned)ch, rate, want, &got, &overrun, &actual,
				 &err) < 0)
		return cli_fail_err(&err);
	double dt = ad_now_s() - t0;
	if (json)
		printf("{\"channels\":%u,\"rate_hz\":%.9g,\"scans_wanted\":%llu,\"scans\":%llu,"
		       "\"overrun\":%s,\"seconds\":%.3f}\n", (unsigned)ch, actual,
		       (unsigned long long)want, (unsigned long long)got,
		       overrun ? "true" : "false", dt);
	else
		printf("bare read: %u channels at %.9g Hz: %llu of %llu scans in %.3f s%s\n",
		       (unsigned)ch, actual, (unsigned long long)got, (unsigned long long)want, dt,
		       overrun ? ", OVERRUN" : "");
	return overrun || got != want ? 1 : 0;
}

/* Without --read or --read-bench: the description of uri, or the list of comedi nodes. */
static int do_describe(const char *uri, int json)
{
	struct ad_error err = CLI_ERROR;
	cJSON *d = NULL;
	int comedi = 0;
	if (!uri) {
		d = list_nodes();
	} else if (strncmp(uri, "comedi:", 7) == 0) {
		comedi = 1;
		if (daq_comedi_describe(uri + 7, &d, &err) < 0)
			return cli_fail_err(&err);
	} else {
		d = describe_generic(uri, &err);
		if (!d)
			return cli_fail_err(&err);
	}
	if (json)
		return cli_json_print(d, 1);
	if (!uri) {
		print_nodes(d);
	} else if (comedi) {
		print_comedi(d);
	} else {
		print_generic(d);
	}
	cJSON_Delete(d);
	return 0;
}

int cmd_devices(int argc, char **argv)
{
	struct devices_cli o = { 0 };
	struct cli_parsed p;
	const char *uri;
	int rc;

	if ((rc = cli_parse(&spec_devices, argc, argv, &o, &p)))
		return rc;
	uri = p.n_args ? p.args[0] : NULL;
	cli_install_log(o.verbose);
	if ((o.read.given || o.bench.given) && !uri)
		rc = cli_usage("--read and --read-bench need a URI");
	else if (o.watch_s > 0 && !o.read.given)
		rc = cli_usage("%s goes with --read", cli_typed(&p, "watch-s"));
	else if (o.read.given)
		rc = do_read(uri, &o);
	else if (o.bench.given)
		rc = do_bench(uri, &o);
	else
		rc = do_describe(uri, o.json);
	cli_parsed_free(&p);
	return rc;
}

AD_COMMAND(devices, "describe a DAQ device (comedi board, sim, replay) for writing a rig file");
