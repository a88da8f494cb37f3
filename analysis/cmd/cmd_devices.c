/*
 * cmd_devices.c - `aerodaq devices [URI] [--json]`: what a device offers,
 * so that a user can write a rig file (board, driver, subdevices,
 * channels, ranges, maxdata, streaming limits). Without a URI it lists the
 * comedi nodes present. Every device describes itself (daq_describe).
 *
 * Two more modes, documented in the man page:
 *   --read SUB/CHAN[/RANGE]  one software-timed reading in range units
 *   [--watch SECONDS]        (checking wiring; repeated with --watch; the
 *                            VM test reads the igniter's AO value back)
 *   --read-bench CH,RATE,S   the benchmark ceiling: a bare comedi read
 *                            loop of CH channels at RATE Hz for S s
 */
#include <dirent.h>
#include <getopt.h>
#include <signal.h>
#include <time.h>
#include <stdlib.h>
#include <string.h>

#include <cJSON.h>

#include "analysis/cmd/cli.h"
#include "common/log.h"
#include "common/util.h"
#include "daq/comedi.h"
#include "daq/device.h"

int cmd_devices(int argc, char **argv);
void help_devices(FILE *out);

void help_devices(FILE *out)
{
	fprintf(out,
		"Usage: aerodaq devices [URI] [--json]\n"
		"       aerodaq devices URI --read SUB/CHAN[/RANGE]\n"
		"\n"
		"Describes a data-acquisition device so that you can write a rig file:\n"
		"board, driver, subdevices, channels, ranges, maxdata and streaming limits.\n"
		"Without URI, lists the comedi devices (/dev/comedi*) present.\n"
		"\n"
		"  URI            comedi:/dev/comediN, sim:stand, sim:balance, replay:FILE\n"
		"  --json         one JSON object on stdout\n"
		"  --read S/C[/R] one reading of subdevice S channel C (range R, default 0)\n"
		"                 in range units (V)\n"
		"  --watch SECS   with --read: a reading every SECS until Ctrl-C\n"
		"  --read-bench CH,RATE,SECONDS\n"
		"                 benchmark: bare comedi read loop (no conversion, no file)\n"
		"\n"
		"Examples:\n"
		"  aerodaq devices\n"
		"  aerodaq devices comedi:/dev/comedi0\n"
		"  aerodaq devices comedi:/dev/comedi0 --read 0/3\n");
}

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

/* ---- any device: its own description (daq_describe) ------------------ */

static cJSON *describe_device(const char *uri, struct ad_error *err)
{
	struct daq_device *dev;
	cJSON *root;
	if (daq_open(uri, &dev, err) < 0)
		return NULL;
	int rc = daq_describe(dev, &root, err);
	daq_close(dev);
	return rc < 0 ? NULL : root;
}

static void print_generic(const cJSON *d)
{
	const cJSON *c;
	printf("%s\n  backend: %s\n  board: %s\n", str(d, "uri"), str(d, "backend"),
	       str(d, "board"));
	cJSON_ArrayForEach(c, cJSON_GetObjectItemCaseSensitive(d, "channels"))
		printf("  channel %d: maxdata %.0f, range %g..%g %s, %s conversion%s%s%s\n",
		       (int)num(c, "channel"), num(c, "maxdata"), num(c, "range_min"),
		       num(c, "range_max"), str(c, "unit"), str(c, "conversion"),
		       *str(c, "name") ? " (" : "", str(c, "name"), *str(c, "name") ? ")" : "");
	cJSON_ArrayForEach(c, cJSON_GetObjectItemCaseSensitive(d, "subdevices"))
		if (strcmp(str(c, "type"), "ai") != 0)
			printf("  subdevice %d: %s, %d channel%s\n", (int)num(c, "index"),
			       str(c, "type"), (int)num(c, "n_channels"),
			       num(c, "n_channels") == 1 ? "" : "s");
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
	struct sigaction sa;
	struct ad_error err = CLI_ERROR;
	memset(&sa, 0, sizeof(sa));
	sa.sa_handler = on_watch_signal;
	sigemptyset(&sa.sa_mask);
	sigaction(SIGINT, &sa, NULL);
	sigaction(SIGTERM, &sa, NULL);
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
		cli_die_err(&err);
	return 0;
}

static int do_read(const char *uri, const char *spec, int json, double watch_s)
{
	long v[3] = { 0, 0, 0 };
	int n = 0;
	char *copy = ad_strdup(spec), *save = NULL;
	for (char *tok = strtok_r(copy, "/", &save); tok; tok = strtok_r(NULL, "/", &save)) {
		if (n >= 3 || ad_parse_long(tok, &v[n]) < 0 || v[n] < 0 || v[n] > 65535) {
			free(copy);
			cli_usage_error("--read: expected SUBDEVICE/CHANNEL[/RANGE], got '%s'", spec);
		}
		n++;
	}
	free(copy);
	if (n < 2)
		cli_usage_error("--read: expected SUBDEVICE/CHANNEL[/RANGE], got '%s'", spec);
	struct ad_error err = CLI_ERROR;
	struct daq_device *dev;
	if (daq_open(uri, &dev, &err) < 0)
		cli_die_err(&err);
	struct daq_channel_req req = { NULL, (int)v[0], (int)v[1], (int)v[2], DAQ_AREF_GROUND };
	double val;
	if (watch_s > 0)
		return watch_loop(dev, &req, watch_s);
	int rc = daq_read_single(dev, &req, &val, &err);
	daq_close(dev);
	if (rc < 0)
		cli_die_err(&err);
	if (json) {
		cJSON *o = cJSON_CreateObject();
		cJSON_AddNumberToObject(o, "subdevice", v[0]);
		cJSON_AddNumberToObject(o, "channel", v[1]);
		cJSON_AddNumberToObject(o, "range", v[2]);
		cJSON_AddNumberToObject(o, "value", val);
		char *s = cJSON_PrintUnformatted(o);
		printf("%s\n", s);
		free(s);
		cJSON_Delete(o);
	} else {
		printf("%.6f\n", val);
	}
	return 0;
}

static int do_bench(const char *uri, const char *spec, int json)
{
	double ch, rate, secs;
	char *copy = ad_strdup(spec);
	char *a = strtok(copy, ","), *b = a ? strtok(NULL, ",") : NULL,
	     *c = b ? strtok(NULL, ",") : NULL;
	if (!c || ad_parse_double(a, &ch) < 0 || ad_parse_double(b, &rate) < 0 ||
	    ad_parse_double(c, &secs) < 0 || ch < 1 || ch > 64 || rate <= 0 || secs <= 0) {
		free(copy);
		cli_usage_error("--read-bench: expected CHANNELS,RATE_HZ,SECONDS, got '%s'", spec);
	}
	free(copy);
	struct ad_error err = CLI_ERROR;
	uint64_t got = 0;
	int overrun = 0;
	double actual = 0;
	uint64_t want = (uint64_t)(rate * secs + 0.5);
	double t0 = ad_now_s();
	if (daq_comedi_bare_read(uri, (unsigned)ch, rate, want, &got, &overrun, &actual,
				 &err) < 0)
		cli_die_err(&err);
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

int cmd_devices(int argc, char **argv)
{
	static const struct option opts[] = {
		{ "json", no_argument, NULL, 'j' },
		{ "read", required_argument, NULL, 'r' },
		{ "read-bench", required_argument, NULL, 'B' },
		{ "watch", required_argument, NULL, 'w' },
		{ "verbose", no_argument, NULL, 'v' },
		{ NULL, 0, NULL, 0 },
	};
	int json = 0, verbose = 0, c;
	double watch_s = 0;
	const char *read_spec = NULL, *bench_spec = NULL;
	cli_set_command("devices");
	while ((c = getopt_long(argc, argv, "jr:v", opts, NULL)) != -1) {
		switch (c) {
		case 'j': json = 1; break;
		case 'r': read_spec = optarg; break;
		case 'B': bench_spec = optarg; break;
		case 'v': verbose = 1; break;
		case 'w': watch_s = cli_double("--watch", optarg, 0.001, 3600); break;
		default: cli_usage_error("unknown option");
		}
	}
	cli_install_log(verbose);
	if (argc - optind > 1)
		cli_usage_error("expected at most one URI, got %d arguments", argc - optind);
	const char *uri = optind < argc ? argv[optind] : NULL;
	if ((read_spec || bench_spec) && !uri)
		cli_usage_error("--read and --read-bench need a URI");
	if (watch_s > 0 && !read_spec)
		cli_usage_error("--watch goes with --read");
	if (read_spec)
		return do_read(uri, read_spec, json, watch_s);
	if (bench_spec)
		return do_bench(uri, bench_spec, json);

	struct ad_error err = CLI_ERROR;
	cJSON *d = NULL;
	if (!uri) {
		d = list_nodes();
	} else {
		d = describe_device(uri, &err);
		if (!d)
			cli_die_err(&err);
	}
	if (json) {
		char *s = cJSON_Print(d);
		printf("%s\n", s);
		free(s);
	} else if (!uri) {
		print_nodes(d);
	} else if (cJSON_GetObjectItemCaseSensitive(d, "driver")) {
		print_comedi(d);	/* a board with a driver: subdevices and streaming limits */
	} else {
		print_generic(d);
	}
	cJSON_Delete(d);
	return 0;
}

AD_COMMAND(devices, "describe a DAQ device (comedi board, sim, replay) for writing a rig file");
