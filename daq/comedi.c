/*
 * comedi.c - the comedi: backend (real DAQ cards through comedilib).
 *
 *   comedi:/dev/comedi0              the board's streaming AI subdevice
 *   comedi:/dev/comedi0?buffer_kb=4  force a 4 KiB kernel buffer (testing
 *                                    the overrun path; normal runs size it
 *                                    for >= 1 s of data themselves)
 *
 * The streaming lifecycle is comedilib's demo/cmd.c and demo/tut3.c
 * (docs/hardware.md): open; channel list of CR_PACK(chan, range, aref);
 * comedi_get_cmd_generic_timed; comedi_command_test until it returns 0
 * (the driver adjusts the timing: the adjusted rate goes back to the
 * caller); size the kernel buffer; comedi_command; read() the fd until it
 * returns 0 (counted) or the caller cancels (continuous); EPIPE means the
 * kernel buffer overflowed.
 *
 * This is the only file that includes comedilib.h. Messages name the rig
 * key to fix: "[channel thrust] range = 7: subdevice 0 has 2 ranges (0..1)".
 */
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <poll.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <comedilib.h>

#include "common/log.h"
#include "common/util.h"
#include "daq/backend.h"
#include "daq/comedi.h"
#include "common/format/rig.h"

/* Passes of comedi_command_test before giving up (demo/cmd.c: "if you
 * can't get a valid command in two tests, the original command wasn't
 * specified very well"; a third covers drivers that adjust in steps). */
#define COMEDI_CMDTEST_PASSES 4
/* The kernel buffer holds at least this much data (docs/hardware.md, overruns). */
#define COMEDI_BUFFER_MIN_S 1.0
/* An adjusted rate further than this from the request is "not achievable". */
#define COMEDI_RATE_TOLERANCE 0.01
/* Bytes read from the fd per read() at most (the user-space buffer). */
#define COMEDI_READ_CHUNK (256 * 1024)
#define COMEDI_MAX_CHANNELS 64

struct comedi_priv {
	comedi_t *dev;
	char path[256];
	char board[160];
	long forced_buffer_bytes;	/* buffer_kb option, 0 none */
	comedi_calibration_t *cal;	/* parsed softcal file, if any */
	int cal_tried;

	/* stream */
	int configured, running, ended;
	unsigned subdev;
	unsigned n_chan;
	unsigned chanlist[COMEDI_MAX_CHANNELS];
	comedi_cmd cmd;
	size_t sample_bytes;		/* 2 (sampl_t) or 4 (lsampl_t) */
	double rate_hz;
	size_t buffer_bytes;		/* kernel buffer actually set */
	uint64_t scans_read;
	unsigned char *ibuf;		/* bytes read, not yet whole scans */
	size_t ibuf_cap, ibuf_fill;

	/* igniter output */
	int out_configured;
	struct daq_output_req out;
	unsigned out_subdev;
	lsampl_t out_on_raw, out_off_raw;
};

/*
 * The rig section and key prefix a channel request came from, for
 * messages. The igniter's continuity request is named "igniter" (its keys
 * are continuity_subdevice, ...); a NULL name is a command-line reading
 * (`aerodaq devices --read`); every other name is a [channel NAME].
 */
static void key_of(const struct daq_channel_req *ch, const char *key, char *buf,
		   size_t size)
{
	if (ch->name && strcmp(ch->name, "igniter") == 0)
		snprintf(buf, size, "[igniter] continuity_%s", key);
	else if (!ch->name)
		snprintf(buf, size, "%s", key);
	else
		snprintf(buf, size, "[channel %s] %s", ch->name ? ch->name : "?", key);
}

static const char *subdev_type_name(int type)
{
	switch (type) {
	case COMEDI_SUBD_UNUSED: return "unused";
	case COMEDI_SUBD_AI: return "ai";
	case COMEDI_SUBD_AO: return "ao";
	case COMEDI_SUBD_DI: return "di";
	case COMEDI_SUBD_DO: return "do";
	case COMEDI_SUBD_DIO: return "dio";
	case COMEDI_SUBD_COUNTER: return "counter";
	case COMEDI_SUBD_TIMER: return "timer";
	case COMEDI_SUBD_MEMORY: return "memory";
	case COMEDI_SUBD_CALIB: return "calib";
	case COMEDI_SUBD_PROC: return "proc";
	case COMEDI_SUBD_SERIAL: return "serial";
	case COMEDI_SUBD_PWM: return "pwm";
	default: return "other";
	}
}

static const char *unit_name(int unit)
{
	switch (unit) {
	case UNIT_volt: return "V";
	case UNIT_mA: return "mA";
	default: return "";
	}
}

static const char *cmderr(void)
{
	return comedi_strerror(comedi_errno());
}

/*
 * Opens the node with a message for the two failures users meet:
 * no such node (driver not loaded or board not attached) and permission
 * (the node belongs to root and the iocard group).
 */
static comedi_t *open_node(const char *path, struct ad_error *err)
{
	struct stat st;
	if (stat(path, &st) != 0 && (errno == EACCES || errno == EPERM)) {
		ad_error_set(err, AD_ERR_DEVICE,
			     "%s: permission denied: add your user to the iocard group "
			     "(sudo adduser $USER iocard, then log in again)", path);
		return NULL;
	}
	if (stat(path, &st) != 0) {
		ad_error_set(err, AD_ERR_DEVICE,
			     "%s: no such device (is the board's driver loaded and the "
			     "board attached? see `comedi_config` and docs/hardware.md)",
			     path);
		return NULL;
	}
	if (!S_ISCHR(st.st_mode)) {
		ad_error_set(err, AD_ERR_DEVICE, "%s: not a comedi device node", path);
		return NULL;
	}
	if (access(path, R_OK | W_OK) != 0 && errno == EACCES) {
		ad_error_set(err, AD_ERR_DEVICE,
			     "%s: permission denied: add your user to the iocard group "
			     "(sudo adduser $USER iocard, then log in again)", path);
		return NULL;
	}
	comedi_t *dev = comedi_open(path);
	if (!dev) {
		int e = errno;
		if (e == EACCES || e == EPERM)
			ad_error_set(err, AD_ERR_DEVICE,
				     "%s: permission denied: add your user to the iocard group "
				     "(sudo adduser $USER iocard, then log in again)", path);
		else
			ad_error_set(err, AD_ERR_DEVICE,
				     "%s: cannot open: %s (no board attached? run comedi_config)",
				     path, e ? strerror(e) : cmderr());
	}
	return dev;
}

/* Splits "PATH?query" into path and the parsed options. */
static int split_uri(const char *rest, char *path, size_t psize,
		     struct daq_uri_opts *o, struct ad_error *err)
{
	static const char *const allowed[] = { "buffer_kb", NULL };
	const char *q = strchr(rest, '?');
	size_t n = q ? (size_t)(q - rest) : strlen(rest);
	memset(o, 0, sizeof(*o));
	if (n == 0 || n >= psize)
		return ad_error_set(err, AD_ERR_ARG,
				    "comedi:%s: expected a device node such as comedi:/dev/comedi0",
				    rest);
	memcpy(path, rest, n);
	path[n] = '\0';
	if (q) {
		int rc = daq_uri_parse(q + 1, o, err);
		if (rc < 0)
			return rc;
		rc = daq_uri_check_known(o, allowed, "comedi", err);
		if (rc < 0)
			return rc;
	}
	return 0;
}

static int comedi_open_op(const char *rest, void **priv, struct ad_error *err)
{
	struct daq_uri_opts o;
	struct comedi_priv *c = calloc(1, sizeof(*c));
	if (!c)
		return ad_error_set(err, AD_ERR_NOMEM, "out of memory");
	int rc = split_uri(rest, c->path, sizeof(c->path), &o, err);
	if (rc < 0)
		goto fail;
	const char *kb = daq_uri_opt(&o, "buffer_kb");
	if (kb) {
		long v;
		if (ad_parse_long(kb, &v) < 0 || v < 1 || v > 1024 * 1024) {
			rc = ad_error_set(err, AD_ERR_ARG,
					  "comedi:%s: buffer_kb: expected an integer 1..1048576 (KiB), got '%s'",
					  rest, kb);
			goto fail;
		}
		c->forced_buffer_bytes = v * 1024;
	}
	c->dev = open_node(c->path, err);
	if (!c->dev) {
		rc = AD_ERR_DEVICE;
		goto fail;
	}
	snprintf(c->board, sizeof(c->board), "%s", comedi_get_board_name(c->dev));
	*priv = c;
	return 0;
fail:
	free(c);
	return rc;
}

static void comedi_close_op(void *p)
{
	struct comedi_priv *c = p;
	if (!c)
		return;
	/* Output low first: nothing else matters as much. */
	if (c->out_configured) {
		if (c->out.analog)
			comedi_data_write(c->dev, c->out_subdev, (unsigned)c->out.channel,
					  (unsigned)c->out.range, AREF_GROUND, c->out_off_raw);
		else
			comedi_dio_write(c->dev, c->out_subdev, (unsigned)c->out.channel, 0);
	}
	if (c->running)
		comedi_cancel(c->dev, c->subdev);
	if (c->cal)
		comedi_cleanup_calibration(c->cal);
	comedi_close(c->dev);
	free(c->ibuf);
	free(c);
}

static const char *comedi_board_op(void *p)
{
	struct comedi_priv *c = p;
	return c->board;
}

/* The streaming AI subdevice when the rig leaves subdevice = -1. */
static int default_read_subdev(comedi_t *dev)
{
	int s = comedi_get_read_subdevice(dev);
	if (s < 0)
		s = comedi_find_subdevice_by_type(dev, COMEDI_SUBD_AI, 0);
	return s;
}

static int aref_of(enum daq_aref a)
{
	switch (a) {
	case DAQ_AREF_COMMON: return AREF_COMMON;
	case DAQ_AREF_DIFF: return AREF_DIFF;
	case DAQ_AREF_OTHER: return AREF_OTHER;
	default: return AREF_GROUND;
	}
}

/* Checks subdevice/channel/range/aref of one request against the board. */
static int check_channel(struct comedi_priv *c, const struct daq_channel_req *ch,
			 int need_ai, unsigned *sub_out, struct ad_error *err)
{
	char key[96];
	int nsub = comedi_get_n_subdevices(c->dev);
	int sub = ch->subdevice;
	if (sub < 0) {
		sub = default_read_subdev(c->dev);
		if (sub < 0) {
			key_of(ch, "subdevice", key, sizeof(key));
			return ad_error_set(err, AD_ERR_DEVICE,
					    "%s: %s (%s) has no analog-input subdevice; set it to one "
					    "listed by `aerodaq devices comedi:%s`", key, c->path,
					    c->board, c->path);
		}
	}
	if (sub >= nsub) {
		key_of(ch, "subdevice", key, sizeof(key));
		return ad_error_set(err, AD_ERR_RANGE, "%s = %d: %s has %d subdevices (0..%d)",
				    key, sub, c->board, nsub, nsub - 1);
	}
	int type = comedi_get_subdevice_type(c->dev, (unsigned)sub);
	if (need_ai && type != COMEDI_SUBD_AI) {
		key_of(ch, "subdevice", key, sizeof(key));
		return ad_error_set(err, AD_ERR_RANGE,
				    "%s = %d: subdevice %d is %s, not analog input", key, sub,
				    sub, subdev_type_name(type));
	}
	int nch = comedi_get_n_channels(c->dev, (unsigned)sub);
	if (ch->channel < 0 || ch->channel >= nch) {
		key_of(ch, "channel", key, sizeof(key));
		return ad_error_set(err, AD_ERR_RANGE, "%s = %d: subdevice %d has %d channels (0..%d)",
				    key, ch->channel, sub, nch, nch - 1);
	}
	int nr = comedi_get_n_ranges(c->dev, (unsigned)sub, (unsigned)ch->channel);
	if (ch->range < 0 || ch->range >= nr) {
		key_of(ch, "range", key, sizeof(key));
		return ad_error_set(err, AD_ERR_RANGE, "%s = %d: subdevice %d has %d ranges (0..%d)",
				    key, ch->range, sub, nr, nr - 1);
	}
	int flags = comedi_get_subdevice_flags(c->dev, (unsigned)sub);
	static const int aref_flag[] = { SDF_GROUND, SDF_COMMON, SDF_DIFF, SDF_OTHER };
	int any = flags & (SDF_GROUND | SDF_COMMON | SDF_DIFF | SDF_OTHER);
	if (any && !(flags & aref_flag[ch->aref & 3])) {
		char have[64] = "";
		for (int i = 0; i < 4; i++)
			if (flags & aref_flag[i]) {
				strcat(have, have[0] ? ", " : "");
				strcat(have, rig_aref_name((enum rig_aref)i));
			}
		key_of(ch, "aref", key, sizeof(key));
		return ad_error_set(err, AD_ERR_RANGE, "%s = %s: subdevice %d supports only %s",
				    key, rig_aref_name((enum rig_aref)ch->aref), sub, have);
	}
	*sub_out = (unsigned)sub;
	return 0;
}

/*
 * The conversion of raw counts to range units for one channel: the
 * board's soft calibration (polynomial from the calibration file written
 * by comedi_soft_calibrate) where the subdevice is soft-calibrated; the
 * hardware-calibrated converter where the board has calibration DACs;
 * else the range's linear conversion (comedi_to_phys).
 */
static int channel_conversion(struct comedi_priv *c, unsigned sub, unsigned chan,
			      unsigned range, struct daq_channel_info *info,
			      struct ad_error *err)
{
	comedi_range *r = comedi_get_range(c->dev, sub, chan, range);
	lsampl_t maxdata = comedi_get_maxdata(c->dev, sub, chan);
	comedi_polynomial_t poly;
	if (!r || maxdata == 0)
		return ad_error_set(err, AD_ERR_DEVICE,
				    "%s: cannot read range %u of subdevice %u channel %u: %s",
				    c->path, range, sub, chan, cmderr());
	memset(info, 0, sizeof(*info));
	info->maxdata = maxdata;
	info->range_min = r->min;
	info->range_max = r->max;
	ad_strlcpy(info->range_unit, unit_name(r->unit), sizeof(info->range_unit));

	int flags = comedi_get_subdevice_flags(c->dev, sub);
	int done = 0;
	if (flags & SDF_SOFT_CALIBRATED) {
		if (!c->cal_tried) {
			char *cpath = comedi_get_default_calibration_path(c->dev);
			c->cal_tried = 1;
			if (cpath) {
				c->cal = comedi_parse_calibration_file(cpath);
				if (!c->cal)
					ad_warn(err, "%s is soft-calibrated but %s cannot be read (run "
						"comedi_soft_calibrate); using the linear range conversion",
						c->path, cpath);
				free(cpath);
			}
		}
		if (c->cal && comedi_get_softcal_converter(sub, chan, range, COMEDI_TO_PHYSICAL,
							   c->cal, &poly) == 0) {
			ad_strlcpy(info->conv_source, "softcal", sizeof(info->conv_source));
			done = 1;
		}
	} else if (comedi_find_subdevice_by_type(c->dev, COMEDI_SUBD_CALIB, 0) >= 0 &&
		   comedi_get_hardcal_converter(c->dev, sub, chan, range, COMEDI_TO_PHYSICAL,
						&poly) == 0) {
		ad_strlcpy(info->conv_source, "hardcal", sizeof(info->conv_source));
		done = 1;
	}
	if (done) {
		unsigned order = poly.order < 4 ? poly.order : 3;
		info->conv.order = order;
		info->conv.origin = poly.expansion_origin;
		for (unsigned i = 0; i <= order; i++)
			info->conv.coef[i] = poly.coefficients[i];
	} else {
		/* comedi_to_phys: min + raw * (max - min) / maxdata */
		info->conv.order = 1;
		info->conv.origin = 0.0;
		info->conv.coef[0] = r->min;
		info->conv.coef[1] = (r->max - r->min) / (double)maxdata;
		ad_strlcpy(info->conv_source, "linear", sizeof(info->conv_source));
	}
	return 0;
}

/* Scan rate of an accepted command, from whichever timer paces it. */
static double cmd_rate_hz(const comedi_cmd *cmd)
{
	if (cmd->scan_begin_src == TRIG_TIMER && cmd->scan_begin_arg > 0)
		return 1e9 / (double)cmd->scan_begin_arg;
	if (cmd->scan_begin_src == TRIG_FOLLOW && cmd->convert_src == TRIG_TIMER &&
	    cmd->convert_arg > 0)
		return 1e9 / ((double)cmd->convert_arg * cmd->chanlist_len);
	return 0.0;
}

/*
 * comedi_get_cmd_generic_timed may pace the scans by the conversion
 * timer alone (scan_begin TRIG_FOLLOW, convert_arg = period / n): the
 * driver then rounds the conversion period (comedi_test: to 1 us) and the
 * error is multiplied by the channel count (20 kHz x 8 channels came out
 * as 20.833 kHz). The rig asks for a scan rate, so when the subdevice has
 * a scan timer, pace the scans by it and leave the conversions inside the
 * scan to the conversion timer.
 */
static void pace_by_scan_timer(comedi_t *dev, unsigned sub, comedi_cmd *cmd,
			       unsigned period_ns)
{
	comedi_cmd mask;
	if (cmd->scan_begin_src != TRIG_FOLLOW)
		return;
	memset(&mask, 0, sizeof(mask));
	if (comedi_get_cmd_src_mask(dev, sub, &mask) < 0 ||
	    !(mask.scan_begin_src & TRIG_TIMER))
		return;
	cmd->scan_begin_src = TRIG_TIMER;
	cmd->scan_begin_arg = period_ns;
}

/*
 * comedi_command_test until it accepts (returns 0). Returns the last
 * result: 0 accepted, > 0 the stage that still failed, < 0 an error.
 */
static int cmd_test_loop(comedi_t *dev, comedi_cmd *cmd)
{
	int ret = -1;
	for (int pass = 0; pass < COMEDI_CMDTEST_PASSES; pass++) {
		ret = comedi_command_test(dev, cmd);
		if (ret <= 0)
			break;
	}
	return ret;
}

/*
 * Sizes the kernel buffer for at least COMEDI_BUFFER_MIN_S of data (or
 * what the caller or the buffer_kb option asks), raising the maximum when
 * allowed (root); warns when it cannot reach one second.
 */
static void size_buffer(struct comedi_priv *c, size_t want_caller, struct ad_error *err)
{
	double bytes_per_s = c->rate_hz * c->n_chan * (double)c->sample_bytes;
	size_t want = (size_t)ceil(bytes_per_s * COMEDI_BUFFER_MIN_S);
	if (want_caller > want)
		want = want_caller;
	if (c->forced_buffer_bytes > 0)
		want = (size_t)c->forced_buffer_bytes;
	int cur = comedi_get_buffer_size(c->dev, c->subdev);
	int max = comedi_get_max_buffer_size(c->dev, c->subdev);
	if (want > UINT_MAX / 2)
		want = UINT_MAX / 2;
	if (max >= 0 && want > (size_t)max)
		/* Only root (CAP_SYS_ADMIN) may raise the maximum. */
		if (comedi_set_max_buffer_size(c->dev, c->subdev, (unsigned)want) >= 0)
			max = comedi_get_max_buffer_size(c->dev, c->subdev);
	size_t target = want;
	if (max >= 0 && target > (size_t)max)
		target = (size_t)max;
	if (c->forced_buffer_bytes > 0 || cur < 0 || (size_t)cur != target) {
		int got = comedi_set_buffer_size(c->dev, c->subdev, (unsigned)target);
		if (got > 0)
			cur = got;
	}
	c->buffer_bytes = cur > 0 ? (size_t)cur : 0;
	if (c->forced_buffer_bytes == 0 && (double)c->buffer_bytes < bytes_per_s * COMEDI_BUFFER_MIN_S)
		ad_warn(err, "%s: kernel buffer is %zu KiB, %.2f s of data at %.6g Hz x %u channels "
			"(less than %.0f s); as root raise it with `comedi_config --read-buffer KB %s`",
			c->path, c->buffer_bytes / 1024,
			bytes_per_s > 0 ? (double)c->buffer_bytes / bytes_per_s : 0.0,
			c->rate_hz, c->n_chan, COMEDI_BUFFER_MIN_S, c->path);
}

/* What one comedi command can carry: channel count, scan period, scan count. */
static int check_stream_config(const struct daq_stream_config *cfg, struct ad_error *err)
{
	if (cfg->n_channels == 0 || cfg->n_channels > COMEDI_MAX_CHANNELS)
		return ad_error_set(err, AD_ERR_ARG, "comedi: %zu channels (expected 1..%d)",
				    cfg->n_channels, COMEDI_MAX_CHANNELS);
	if (!(cfg->rate_hz > 0) || 1e9 / cfg->rate_hz > (double)UINT_MAX || 1e9 / cfg->rate_hz < 1)
		return ad_error_set(err, AD_ERR_RANGE,
				    "[rig] rate_hz = %g: expected 0.25 Hz .. 1 GHz", cfg->rate_hz);
	if (cfg->n_scans > UINT_MAX)
		return ad_error_set(err, AD_ERR_RANGE,
				    "comedi: %llu scans exceed the board's counted-acquisition limit "
				    "(%u); shorten the run or acquire continuously",
				    (unsigned long long)cfg->n_scans, UINT_MAX);
	return 0;
}

/*
 * The channel list: every request checked against the board and on one
 * streaming subdevice (one comedi command streams one subdevice), packed
 * as CR_PACK, with its conversion in infos; the subdevice in c->subdev.
 */
static int build_chanlist(struct comedi_priv *c, const struct daq_stream_config *cfg,
			  struct daq_channel_info *infos, struct ad_error *err)
{
	char key[96];
	unsigned sub0 = 0;
	int rc;

	for (size_t i = 0; i < cfg->n_channels; i++) {
		const struct daq_channel_req *ch = &cfg->channels[i];
		unsigned sub;
		rc = check_channel(c, ch, 1, &sub, err);
		if (rc < 0)
			return rc;
		if (i == 0) {
			sub0 = sub;
		} else if (sub != sub0) {
			key_of(ch, "subdevice", key, sizeof(key));
			return ad_error_set(err, AD_ERR_RANGE,
					    "%s = %u: every streamed channel must be on one subdevice "
					    "(channel %s is on %u)", key, sub, cfg->channels[0].name,
					    sub0);
		}
		c->chanlist[i] = CR_PACK((unsigned)ch->channel, (unsigned)ch->range,
					 (unsigned)aref_of(ch->aref));
		rc = channel_conversion(c, sub, (unsigned)ch->channel, (unsigned)ch->range,
					&infos[i], err);
		if (rc < 0)
			return rc;
	}
	int flags = comedi_get_subdevice_flags(c->dev, sub0);
	if (flags < 0 || !(flags & SDF_CMD_READ)) {
		key_of(&cfg->channels[0], "subdevice", key, sizeof(key));
		return ad_error_set(err, AD_ERR_DEVICE,
				    "%s = %u: subdevice %u of %s cannot stream (no SDF_CMD_READ); "
				    "streaming acquisitions need a subdevice listed with "
				    "\"streaming\" by `aerodaq devices`", key, sub0, sub0, c->board);
	}
	c->subdev = sub0;
	c->n_chan = (unsigned)cfg->n_channels;
	c->sample_bytes = (flags & SDF_LSAMPL) ? sizeof(lsampl_t) : sizeof(sampl_t);
	return 0;
}

/*
 * The timed command for cfg (demo/cmd.c): the generic timed command
 * paced by the scan timer, counted or continuous, through the command
 * test; the scan rate the driver accepted in *rate (0 if none).
 * Returns the last command test (0 accepted, > 0 the stage that failed).
 */
static int build_command(struct comedi_priv *c, const struct daq_stream_config *cfg,
			 double *rate, struct ad_error *err)
{
	unsigned period_ns = (unsigned)llround(1e9 / cfg->rate_hz);
	int rc;

	memset(&c->cmd, 0, sizeof(c->cmd));
	if (comedi_get_cmd_generic_timed(c->dev, c->subdev, &c->cmd, c->n_chan, period_ns) < 0)
		return ad_error_set(err, AD_ERR_DEVICE,
				    "%s: subdevice %u cannot do timed acquisitions: %s",
				    c->path, c->subdev, cmderr());
	pace_by_scan_timer(c->dev, c->subdev, &c->cmd, period_ns);
	c->cmd.chanlist = c->chanlist;
	c->cmd.chanlist_len = c->n_chan;
	c->cmd.scan_end_arg = c->n_chan;
	c->cmd.stop_src = cfg->n_scans > 0 ? TRIG_COUNT : TRIG_NONE;
	c->cmd.stop_arg = cfg->n_scans > 0 ? (unsigned)cfg->n_scans : 0;
	rc = cmd_test_loop(c->dev, &c->cmd);
	if (rc < 0)
		return ad_error_set(err, AD_ERR_DEVICE, "%s: comedi_command_test: %s", c->path,
				    cmderr());
	*rate = cmd_rate_hz(&c->cmd);
	if (rc == 0 && fabs(*rate - cfg->rate_hz) > COMEDI_RATE_TOLERANCE * cfg->rate_hz &&
	    c->cmd.scan_begin_src == TRIG_TIMER && c->cmd.convert_src == TRIG_TIMER) {
		/*
		 * The conversion period (scan period / n) was rounded up and n
		 * of them no longer fit in the scan (comedi_test: 8 channels at
		 * 10 kHz, 12.5 us -> 13 us, 104 us per scan). Convert the
		 * channels of a scan as fast as the board can instead (convert
		 * 1 ns: the driver raises it to its minimum), which also keeps
		 * the channels of a scan closest together in time.
		 */
		c->cmd.scan_begin_arg = period_ns;
		c->cmd.convert_arg = 1;
		rc = cmd_test_loop(c->dev, &c->cmd);
		if (rc < 0)
			return ad_error_set(err, AD_ERR_DEVICE, "%s: comedi_command_test: %s",
					    c->path, cmderr());
		*rate = cmd_rate_hz(&c->cmd);
	}
	return rc;
}

/* The user-space buffer: whole scans, at most COMEDI_READ_CHUNK bytes. */
static int size_read_buffer(struct comedi_priv *c, struct ad_error *err)
{
	size_t scan_bytes = c->n_chan * c->sample_bytes;
	size_t cap = COMEDI_READ_CHUNK - COMEDI_READ_CHUNK % scan_bytes;
	if (cap < scan_bytes)
		cap = scan_bytes;
	unsigned char *nb = realloc(c->ibuf, cap);
	if (!nb)
		return ad_error_set(err, AD_ERR_NOMEM, "out of memory");
	c->ibuf = nb;
	c->ibuf_cap = cap;
	c->ibuf_fill = 0;
	return 0;
}

static int comedi_configure_op(void *p, const struct daq_stream_config *cfg,
			       double *actual_rate_hz, struct daq_channel_info *infos,
			       struct ad_error *err)
{
	struct comedi_priv *c = p;
	double rate = 0.0;
	int rc;
	if (c->running) {
		comedi_cancel(c->dev, c->subdev);
		c->running = 0;
	}
	c->configured = 0;
	if ((rc = check_stream_config(cfg, err)) < 0 ||
	    (rc = build_chanlist(c, cfg, infos, err)) < 0 ||
	    (rc = build_command(c, cfg, &rate, err)) < 0)
		return rc;
	if (rc > 0 || rate <= 0)
		return ad_error_set(err, AD_ERR_RANGE,
				    "[rig] rate_hz = %g: %s refuses %u channels at this rate "
				    "(command test stage %d); the driver proposes %.6g Hz",
				    cfg->rate_hz, c->board, c->n_chan, rc, rate);
	if (fabs(rate - cfg->rate_hz) > COMEDI_RATE_TOLERANCE * cfg->rate_hz)
		return ad_error_set(err, AD_ERR_RANGE,
				    "[rig] rate_hz = %g: not achievable with %u channels on %s; "
				    "the nearest rate it can scan at is %.6g Hz (set rate_hz to that)",
				    cfg->rate_hz, c->n_chan, c->board, rate);
	c->rate_hz = rate;
	*actual_rate_hz = rate;
	if (rate != cfg->rate_hz)
		ad_warn(err, "%s: the driver adjusted the scan rate from %g Hz to %.10g Hz "
			"(%.0f ns per scan); the run uses and records the adjusted rate",
			c->path, cfg->rate_hz, rate, 1e9 / rate);

	size_buffer(c, cfg->buffer_bytes, err);
	rc = size_read_buffer(c, err);
	if (rc < 0)
		return rc;
	c->configured = 1;
	return 0;
}

static int comedi_start_op(void *p, struct ad_error *err)
{
	struct comedi_priv *c = p;
	if (!c->configured)
		return ad_error_set(err, AD_ERR_ARG, "comedi: start before configure");
	/* demo/cmd.c: make the command's subdevice the 'read' one of the fd
	 * (kernels before 3.19 lack this; then it must already be). */
	if (comedi_get_read_subdevice(c->dev) != (int)c->subdev)
		comedi_set_read_subdevice(c->dev, c->subdev);
	comedi_cmd cmd = c->cmd;	/* comedi_command may modify it */
	if (comedi_command(c->dev, &cmd) < 0) {
		int e = comedi_errno();
		if (e == EBUSY)
			return ad_error_set(err, AD_ERR_DEVICE,
					    "%s: subdevice %u is busy (another program is acquiring "
					    "from it)", c->path, c->subdev);
		return ad_error_set(err, AD_ERR_DEVICE, "%s: comedi_command: %s", c->path,
				    comedi_strerror(e));
	}
	c->running = 1;
	c->ended = 0;
	c->scans_read = 0;
	c->ibuf_fill = 0;
	return 0;
}

/* Converts whole scans of the byte buffer into buf; keeps the remainder. */
static size_t take_scans(struct comedi_priv *c, uint32_t *buf, size_t max_scans)
{
	size_t scan_bytes = c->n_chan * c->sample_bytes;
	size_t scans = c->ibuf_fill / scan_bytes;
	if (scans > max_scans)
		scans = max_scans;
	size_t n = scans * c->n_chan;
	if (c->sample_bytes == sizeof(lsampl_t)) {
		const lsampl_t *s = (const lsampl_t *)(void *)c->ibuf;
		for (size_t i = 0; i < n; i++)
			buf[i] = s[i];
	} else {
		const sampl_t *s = (const sampl_t *)(void *)c->ibuf;
		for (size_t i = 0; i < n; i++)
			buf[i] = s[i];
	}
	size_t used = scans * scan_bytes;
	memmove(c->ibuf, c->ibuf + used, c->ibuf_fill - used);
	c->ibuf_fill -= used;
	c->scans_read += scans;
	return scans;
}

static long comedi_read_op(void *p, uint32_t *buf, size_t max_scans, int timeout_ms,
			   struct ad_error *err)
{
	struct comedi_priv *c = p;
	size_t scan_bytes = c->n_chan * c->sample_bytes;
	if (!c->configured)
		return ad_error_set(err, AD_ERR_ARG, "comedi: read before configure");
	if (max_scans == 0)
		return ad_error_set(err, AD_ERR_ARG, "comedi: read of 0 scans");
	if (c->ibuf_fill >= scan_bytes)
		return (long)take_scans(c, buf, max_scans);
	if (c->ended || !c->running)
		return 0;

	int fd = comedi_fileno(c->dev);
	struct pollfd pfd = { .fd = fd, .events = POLLIN };
	int pr = poll(&pfd, 1, timeout_ms);
	if (pr == 0)
		return AD_ERR_AGAIN;
	if (pr < 0) {
		if (errno == EINTR)
			return AD_ERR_AGAIN;	/* the caller checks its run flag */
		return ad_error_set(err, AD_ERR_IO, "%s: poll: %s", c->path, strerror(errno));
	}
	size_t want = max_scans * scan_bytes;
	if (want > c->ibuf_cap)
		want = c->ibuf_cap;
	if (want <= c->ibuf_fill)
		want = c->ibuf_fill + scan_bytes;
	ssize_t n = read(fd, c->ibuf + c->ibuf_fill, want - c->ibuf_fill);
	if (n < 0) {
		int e = errno;
		if (e == EINTR || e == EAGAIN)
			return AD_ERR_AGAIN;
		c->ended = 1;
		if (e == EPIPE) {
			double held_s = (double)c->buffer_bytes /
					(c->rate_hz * (double)scan_bytes);
			return ad_error_set(err, AD_ERR_OVERRUN,
					    "buffer overrun after %llu scans (t = %.3f s): the kernel "
					    "buffer (%zu KiB, %.3f s of data at %.6g Hz) filled before "
					    "aerodaq read it and samples were lost; lower rate_hz, use "
					    "fewer channels or a faster disk",
					    (unsigned long long)c->scans_read,
					    (double)c->scans_read / c->rate_hz, c->buffer_bytes / 1024,
					    held_s, c->rate_hz);
		}
		if (e == ENODEV || e == EIO)
			return ad_error_set(err, AD_ERR_DEVICE, "%s: device lost: %s", c->path,
					    strerror(e));
		return ad_error_set(err, AD_ERR_IO, "%s: read: %s", c->path, strerror(e));
	}
	if (n == 0) {
		/* End of a counted acquisition (or after comedi_cancel). */
		c->ended = 1;
		c->running = 0;
		if (c->ibuf_fill)
			ad_warn(err, "%s: %zu bytes of a partial scan dropped at the end", c->path,
				c->ibuf_fill);
		c->ibuf_fill = 0;
		return 0;
	}
	c->ibuf_fill += (size_t)n;
	if (c->ibuf_fill < scan_bytes)
		return AD_ERR_AGAIN;
	return (long)take_scans(c, buf, max_scans);
}

static int comedi_stop_op(void *p)
{
	struct comedi_priv *c = p;
	if (c->running || !c->ended) {
		if (c->configured)
			comedi_cancel(c->dev, c->subdev);
	}
	c->running = 0;
	c->ended = 1;
	c->ibuf_fill = 0;
	return 0;
}

/* ---- igniter output and single readings ------------------------------ */

static int comedi_output_configure_op(void *p, const struct daq_output_req *req,
				      struct ad_error *err)
{
	struct comedi_priv *c = p;
	int nsub = comedi_get_n_subdevices(c->dev);
	int sub = req->subdevice;
	const char *want = req->analog ? "ao" : "dio";
	if (sub < 0) {
		if (req->analog) {
			sub = comedi_find_subdevice_by_type(c->dev, COMEDI_SUBD_AO, 0);
		} else {
			sub = comedi_find_subdevice_by_type(c->dev, COMEDI_SUBD_DIO, 0);
			if (sub < 0)
				sub = comedi_find_subdevice_by_type(c->dev, COMEDI_SUBD_DO, 0);
		}
		if (sub < 0)
			return ad_error_set(err, AD_ERR_DEVICE,
					    "[igniter] output = %s: %s has no %s subdevice", want,
					    c->board, req->analog ? "analog-output" : "digital-output");
	}
	if (sub >= nsub)
		return ad_error_set(err, AD_ERR_RANGE,
				    "[igniter] output_subdevice = %d: %s has %d subdevices (0..%d)",
				    sub, c->board, nsub, nsub - 1);
	int type = comedi_get_subdevice_type(c->dev, (unsigned)sub);
	int ok = req->analog ? type == COMEDI_SUBD_AO
			     : (type == COMEDI_SUBD_DIO || type == COMEDI_SUBD_DO);
	if (!ok)
		return ad_error_set(err, AD_ERR_RANGE,
				    "[igniter] output_subdevice = %d: subdevice %d is %s, but "
				    "output = %s needs %s", sub, sub, subdev_type_name(type), want,
				    req->analog ? "an ao subdevice" : "a dio or do subdevice");
	int nch = comedi_get_n_channels(c->dev, (unsigned)sub);
	if (req->channel < 0 || req->channel >= nch)
		return ad_error_set(err, AD_ERR_RANGE,
				    "[igniter] output_channel = %d: subdevice %d has %d channels (0..%d)",
				    req->channel, sub, nch, nch - 1);
	c->out = *req;
	c->out_subdev = (unsigned)sub;
	if (req->analog) {
		int nr = comedi_get_n_ranges(c->dev, (unsigned)sub, (unsigned)req->channel);
		if (req->range < 0 || req->range >= nr)
			return ad_error_set(err, AD_ERR_RANGE,
					    "[igniter] ao_range = %d: subdevice %d has %d ranges (0..%d)",
					    req->range, sub, nr, nr - 1);
		comedi_range *r = comedi_get_range(c->dev, (unsigned)sub, (unsigned)req->channel,
						   (unsigned)req->range);
		lsampl_t maxdata = comedi_get_maxdata(c->dev, (unsigned)sub, (unsigned)req->channel);
		if (!r)
			return ad_error_set(err, AD_ERR_DEVICE, "%s: %s", c->path, cmderr());
		if (req->on_value < r->min || req->on_value > r->max)
			return ad_error_set(err, AD_ERR_RANGE,
					    "[igniter] on_voltage = %g: outside ao_range %d (%g..%g %s)",
					    req->on_value, req->range, r->min, r->max,
					    unit_name(r->unit));
		double off = 0.0 < r->min ? r->min : 0.0;
		c->out_on_raw = comedi_from_phys(req->on_value, r, maxdata);
		c->out_off_raw = comedi_from_phys(off, r, maxdata);
		if (comedi_data_write(c->dev, c->out_subdev, (unsigned)req->channel,
				      (unsigned)req->range, AREF_GROUND, c->out_off_raw) < 0)
			return ad_error_set(err, AD_ERR_DEVICE,
					    "[igniter] output_subdevice = %d: cannot write channel %d: %s",
					    sub, req->channel, cmderr());
	} else {
		if (type == COMEDI_SUBD_DIO &&
		    comedi_dio_config(c->dev, c->out_subdev, (unsigned)req->channel,
				      COMEDI_OUTPUT) < 0)
			return ad_error_set(err, AD_ERR_DEVICE,
					    "[igniter] output_channel = %d: cannot make the line an "
					    "output: %s", req->channel, cmderr());
		if (comedi_dio_write(c->dev, c->out_subdev, (unsigned)req->channel, 0) < 0)
			return ad_error_set(err, AD_ERR_DEVICE,
					    "[igniter] output_channel = %d: cannot write the line: %s",
					    req->channel, cmderr());
	}
	c->out_configured = 1;
	return 0;
}

static int comedi_output_set_op(void *p, int on, struct ad_error *err)
{
	struct comedi_priv *c = p;
	if (!c->out_configured)
		return ad_error_set(err, AD_ERR_ARG, "comedi: output not configured");
	int rc;
	if (c->out.analog)
		rc = comedi_data_write(c->dev, c->out_subdev, (unsigned)c->out.channel,
				       (unsigned)c->out.range, AREF_GROUND,
				       on ? c->out_on_raw : c->out_off_raw);
	else
		rc = comedi_dio_write(c->dev, c->out_subdev, (unsigned)c->out.channel, on ? 1 : 0);
	if (rc < 0)
		return ad_error_set(err, AD_ERR_DEVICE, "%s: igniter output write failed: %s",
				    c->path, cmderr());
	return 0;
}

static int comedi_read_single_op(void *p, const struct daq_channel_req *ch, double *value,
				 struct ad_error *err)
{
	struct comedi_priv *c = p;
	unsigned sub;
	struct daq_channel_info info;
	int rc = check_channel(c, ch, 0, &sub, err);
	if (rc < 0)
		return rc;
	rc = channel_conversion(c, sub, (unsigned)ch->channel, (unsigned)ch->range, &info, err);
	if (rc < 0)
		return rc;
	lsampl_t raw;
	if (comedi_data_read(c->dev, sub, (unsigned)ch->channel, (unsigned)ch->range,
			     (unsigned)aref_of(ch->aref), &raw) < 0) {
		int e = comedi_errno();
		char key[96];
		key_of(ch, "subdevice", key, sizeof(key));
		if (e == EBUSY)
			return ad_error_set(err, AD_ERR_DEVICE,
					    "%s = %u: subdevice %u is busy streaming; a single reading "
					    "needs a subdevice that is not acquiring", key, sub, sub);
		return ad_error_set(err, AD_ERR_DEVICE, "%s: reading subdevice %u channel %d: %s",
				    c->path, sub, ch->channel, comedi_strerror(e));
	}
	*value = daq_raw_to_range(&info.conv, raw);
	return 0;
}

/* ---- description for `aerodaq devices` ------------------------------- */

/*
 * The fastest scan period the driver accepts for n channels: a generic
 * timed command asking for 1 ns, adjusted up by comedi_command_test.
 */
static unsigned min_scan_period_ns(comedi_t *dev, unsigned sub, unsigned n)
{
	unsigned chans[COMEDI_MAX_CHANNELS];
	comedi_cmd cmd;
	if (n > COMEDI_MAX_CHANNELS)
		n = COMEDI_MAX_CHANNELS;
	for (unsigned i = 0; i < n; i++)
		chans[i] = CR_PACK(i, 0, AREF_GROUND);
	memset(&cmd, 0, sizeof(cmd));
	if (comedi_get_cmd_generic_timed(dev, sub, &cmd, n, 1) < 0)
		return 0;
	cmd.chanlist = chans;
	cmd.chanlist_len = n;
	cmd.scan_end_arg = n;
	cmd.stop_src = TRIG_COUNT;
	cmd.stop_arg = 1;
	if (cmd_test_loop(dev, &cmd) != 0)
		return 0;
	double r = cmd_rate_hz(&cmd);
	return r > 0 ? (unsigned)llround(1e9 / r) : 0;
}

static void add_streaming(cJSON *o, comedi_t *dev, unsigned sub, int flags, int nch)
{
	cJSON *s = cJSON_AddObjectToObject(o, "streaming");
	cJSON_AddBoolToObject(s, "read", (flags & SDF_CMD_READ) != 0);
	cJSON_AddBoolToObject(s, "write", (flags & SDF_CMD_WRITE) != 0);
	unsigned p1 = min_scan_period_ns(dev, sub, 1);
	unsigned pn = min_scan_period_ns(dev, sub, (unsigned)nch);
	cJSON_AddNumberToObject(s, "min_scan_period_ns_1ch", p1);
	cJSON_AddNumberToObject(s, "max_rate_hz_1ch", p1 ? 1e9 / p1 : 0);
	cJSON_AddNumberToObject(s, "min_scan_period_ns_all", pn);
	cJSON_AddNumberToObject(s, "max_rate_hz_all", pn ? 1e9 / pn : 0);
	cJSON_AddNumberToObject(s, "buffer_bytes", comedi_get_buffer_size(dev, sub));
	cJSON_AddNumberToObject(s, "max_buffer_bytes", comedi_get_max_buffer_size(dev, sub));
}

/* One subdevice: type, flags, channels, maxdata, aref, channel 0's ranges, streaming. */
static cJSON *describe_subdevice(comedi_t *dev, int s)
{
	static const struct { int bit; const char *name; } fnames[] = {
		{ SDF_READABLE, "readable" }, { SDF_WRITABLE, "writable" },
		{ SDF_CMD_READ, "cmd_read" }, { SDF_CMD_WRITE, "cmd_write" },
		{ SDF_LSAMPL, "lsampl" }, { SDF_SOFT_CALIBRATED, "soft_calibrated" },
		{ SDF_MAXDATA, "maxdata_per_channel" }, { SDF_RANGETYPE, "range_per_channel" },
		{ SDF_INTERNAL, "internal" }, { SDF_MMAP, "mmap" },
	};
	static const int aflags[] = { SDF_GROUND, SDF_COMMON, SDF_DIFF, SDF_OTHER };
	cJSON *so = cJSON_CreateObject();
	int type = comedi_get_subdevice_type(dev, (unsigned)s);
	int flags = comedi_get_subdevice_flags(dev, (unsigned)s);
	int nch = comedi_get_n_channels(dev, (unsigned)s);

	cJSON_AddNumberToObject(so, "index", s);
	cJSON_AddStringToObject(so, "type", subdev_type_name(type));
	cJSON *fl = cJSON_AddArrayToObject(so, "flags");
	if (flags > 0)
		for (size_t i = 0; i < AD_ARRAY_SIZE(fnames); i++)
			if (flags & fnames[i].bit)
				cJSON_AddItemToArray(fl, cJSON_CreateString(fnames[i].name));
	cJSON_AddNumberToObject(so, "n_channels", nch);
	if (type == COMEDI_SUBD_UNUSED || nch <= 0)
		return so;
	cJSON_AddNumberToObject(so, "maxdata", comedi_get_maxdata(dev, (unsigned)s, 0));
	cJSON_AddBoolToObject(so, "maxdata_per_channel", flags > 0 && (flags & SDF_MAXDATA));
	cJSON_AddNumberToObject(so, "sample_bytes", flags > 0 && (flags & SDF_LSAMPL) ? 4 : 2);
	cJSON *ar = cJSON_AddArrayToObject(so, "aref");
	for (int i = 0; i < 4; i++)
		if (flags > 0 && (flags & aflags[i]))
			cJSON_AddItemToArray(ar, cJSON_CreateString(rig_aref_name((enum rig_aref)i)));
	cJSON_AddArrayToObject(so, "ranges");
	int nr = comedi_get_n_ranges(dev, (unsigned)s, 0);
	for (int r = 0; r < nr; r++) {
		comedi_range *rg = comedi_get_range(dev, (unsigned)s, 0, (unsigned)r);
		if (rg)
			daq_describe_range(so, r, rg->min, rg->max, unit_name(rg->unit));
	}
	cJSON_AddBoolToObject(so, "ranges_per_channel", flags > 0 && (flags & SDF_RANGETYPE));
	if (flags > 0 && (flags & (SDF_CMD_READ | SDF_CMD_WRITE)))
		add_streaming(so, dev, (unsigned)s, flags, nch);
	return so;
}

/* The board behind dev (opened from path) into root (daq_comedi_describe's keys). */
static void describe_board(comedi_t *dev, const char *path, cJSON *root)
{
	char vbuf[32];
	int v = comedi_get_version_code(dev);

	cJSON_AddStringToObject(root, "path", path);
	cJSON_AddStringToObject(root, "board", comedi_get_board_name(dev));
	cJSON_AddStringToObject(root, "driver", comedi_get_driver_name(dev));
	snprintf(vbuf, sizeof(vbuf), "%d.%d.%d", (v >> 16) & 0xff, (v >> 8) & 0xff, v & 0xff);
	cJSON_AddStringToObject(root, "version", vbuf);
	cJSON *subs = cJSON_AddArrayToObject(root, "subdevices");
	int nsub = comedi_get_n_subdevices(dev);
	for (int s = 0; s < nsub; s++)
		cJSON_AddItemToArray(subs, describe_subdevice(dev, s));
}

int daq_comedi_describe(const char *path_in, cJSON **out, struct ad_error *err)
{
	char path[256];
	struct daq_uri_opts o;
	int rc = split_uri(path_in, path, sizeof(path), &o, err);
	if (rc < 0)
		return rc;
	comedi_t *dev = open_node(path, err);
	if (!dev)
		return AD_ERR_DEVICE;
	cJSON *root = cJSON_CreateObject();
	describe_board(dev, path, root);
	comedi_close(dev);
	*out = root;
	return 0;
}

static int comedi_describe_op(void *p, cJSON *root, struct ad_error *err)
{
	struct comedi_priv *c = p;

	(void)err;
	describe_board(c->dev, c->path, root);
	return 0;
}

/* ---- benchmark ceiling ---------------------------------------------- */

int daq_comedi_bare_read(const char *uri, unsigned n_channels, double rate_hz,
			 uint64_t n_scans, uint64_t *scans_read, int *overrun,
			 double *actual_rate_hz, struct ad_error *err)
{
	char path[256];
	struct daq_uri_opts o;
	unsigned chans[COMEDI_MAX_CHANNELS];
	comedi_cmd cmd;
	size_t scheme_len = strlen(daq_comedi_ops.scheme);
	if (strncmp(uri, daq_comedi_ops.scheme, scheme_len) != 0 || uri[scheme_len] != ':')
		return ad_error_set(err, AD_ERR_ARG,
				    "%s: the bare read loop reads a comedi board (comedi:/dev/comediN)",
				    uri);
	int rc = split_uri(uri + scheme_len + 1, path, sizeof(path), &o, err);
	if (rc < 0)
		return rc;
	if (n_channels == 0 || n_channels > COMEDI_MAX_CHANNELS || n_scans > UINT_MAX ||
	    !(rate_hz > 0))
		return ad_error_set(err, AD_ERR_ARG, "bare read: bad channels/scans/rate");
	comedi_t *dev = open_node(path, err);
	if (!dev)
		return AD_ERR_DEVICE;
	int sub = default_read_subdev(dev);
	unsigned char *buf = NULL;
	rc = ad_error_set(err, AD_ERR_DEVICE, "%s: no streaming subdevice", path);
	if (sub < 0)
		goto out;
	for (unsigned i = 0; i < n_channels; i++)
		chans[i] = CR_PACK(i, 0, AREF_GROUND);
	memset(&cmd, 0, sizeof(cmd));
	if (comedi_get_cmd_generic_timed(dev, (unsigned)sub, &cmd, n_channels,
					 (unsigned)llround(1e9 / rate_hz)) < 0)
		goto out;
	pace_by_scan_timer(dev, (unsigned)sub, &cmd, (unsigned)llround(1e9 / rate_hz));
	cmd.chanlist = chans;
	cmd.chanlist_len = n_channels;
	cmd.scan_end_arg = n_channels;
	cmd.stop_src = TRIG_COUNT;
	cmd.stop_arg = (unsigned)n_scans;
	if (cmd_test_loop(dev, &cmd) != 0) {
		rc = ad_error_set(err, AD_ERR_RANGE, "%s: rate %g Hz refused", path, rate_hz);
		goto out;
	}
	*actual_rate_hz = cmd_rate_hz(&cmd);
	int flags = comedi_get_subdevice_flags(dev, (unsigned)sub);
	size_t bps = (flags & SDF_LSAMPL) ? 4 : 2;
	size_t want = (size_t)ceil(*actual_rate_hz * n_channels * bps * COMEDI_BUFFER_MIN_S);
	comedi_set_max_buffer_size(dev, (unsigned)sub, (unsigned)want);
	comedi_set_buffer_size(dev, (unsigned)sub, (unsigned)want);
	buf = malloc(COMEDI_READ_CHUNK);
	if (!buf) {
		rc = ad_error_set(err, AD_ERR_NOMEM, "out of memory");
		goto out;
	}
	if (comedi_command(dev, &cmd) < 0) {
		rc = ad_error_set(err, AD_ERR_DEVICE, "%s: comedi_command: %s", path, cmderr());
		goto out;
	}
	uint64_t bytes = 0;
	*overrun = 0;
	for (;;) {
		ssize_t n = read(comedi_fileno(dev), buf, COMEDI_READ_CHUNK);
		if (n < 0 && errno == EINTR)
			continue;
		if (n < 0) {
			*overrun = errno == EPIPE;
			break;
		}
		if (n == 0)
			break;
		bytes += (uint64_t)n;
	}
	comedi_cancel(dev, (unsigned)sub);
	*scans_read = bytes / (bps * n_channels);
	rc = 0;
out:
	free(buf);
	comedi_close(dev);
	return rc;
}

const struct daq_backend_ops daq_comedi_ops = {
	.scheme = "comedi",
	/* a board without an output subdevice says so when one is configured */
	.caps = DAQ_CAP_OUTPUT | DAQ_CAP_READ_SINGLE,
	.open = comedi_open_op,
	.close = comedi_close_op,
	.board_name = comedi_board_op,
	.describe = comedi_describe_op,
	.configure = comedi_configure_op,
	.start = comedi_start_op,
	.read = comedi_read_op,
	.stop = comedi_stop_op,
	.output_configure = comedi_output_configure_op,
	.output_set = comedi_output_set_op,
	.read_single = comedi_read_single_op,
};
