/*
 * replay.c - the replay backend, `replay:PATH[?speed=max|realtime]`: plays
 * a run file back through the device interface (libsigrok's
 * virtual-session habit), so that acquisition code and tests can run on
 * recorded data. Raw counts come from the channels' raw columns, the rate
 * from rate_hz, and each channel's maxdata, range and conversion from the
 * channel metadata (struct runfile_channel, as the reader typed it). Scan order: the stream config's
 * channels select by `channel` = position of the channel in the file
 * (0-based); subdevice, range and aref are not used.
 */
#include "daq/backend.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common/util.h"
#include "common/format/runfile.h"

/* Channels a replayed file may have (more than a rig allows: RIG_MAX_CHANNELS). */
#define REPLAY_MAX_CHANNELS 64

struct replay_channel {
	char name[64];
	int column;			/* raw column in the table */
	uint32_t *raw;			/* n_rows counts */
	struct daq_channel_info info;
};

struct replay {
	char path[4096];
	int realtime;
	double rate_hz;
	size_t n_rows;
	size_t n_file_ch;
	struct replay_channel *ch;
	/* configured stream */
	size_t n_sel;
	size_t *sel;
	uint64_t limit;
	uint64_t pos;
	double t0_s;
	int running;
	char board[128];
};

static const char *const replay_options[] = { "speed", NULL };

/*
 * The file's replayable channels: those with a raw-count column, in the
 * order their metadata appears (the reader has typed and range-checked
 * every channel key: common/format/runfile_meta.c).
 */
static size_t replay_channels(const struct ad_table *t, const struct runfile_channel **out,
			      size_t max)
{
	size_t n = 0;

	for (size_t i = 0; i < t->n_channels && n < max; i++)
		if (t->channels[i].have & RUNFILE_HAVE_RAW_COLUMN)
			out[n++] = &t->channels[i];
	return n;
}

static int select_raw(const struct ad_table *t, unsigned char *want, void *user,
		      struct ad_error *err)
{
	const struct runfile_channel *chs[REPLAY_MAX_CHANNELS];
	size_t n;
	(void)user;

	if (!t->is_runfile)
		return ad_error_set(err, AD_ERR_FORMAT,
				    "%s: not an aerodaq run file (replay needs one; its first line is '# aerodaq-run: 1')",
				    t->path);
	n = replay_channels(t, chs, REPLAY_MAX_CHANNELS);
	if (n == 0)
		return ad_error_set(err, AD_ERR_FORMAT,
				    "%s: the run file has no raw-count columns (no channel.NAME.raw_column metadata); it cannot be replayed",
				    t->path);
	for (size_t i = 0; i < n; i++) {
		int c = table_column(t, chs[i]->raw_column);
		if (c < 0)
			return ad_error_set(err, AD_ERR_FORMAT,
					    "%s: channel.%s.raw_column names '%s', which is not a column of the file",
					    t->path, chs[i]->name, chs[i]->raw_column);
		want[c] = 1;
	}
	return 0;
}

/* The device facts of a channel, from its run-file description. */
static int load_channel(const struct ad_table *t, const struct runfile_channel *d,
			struct replay_channel *ch, struct ad_error *err)
{
	static const struct {
		unsigned bit;
		const char *key;
	} required[] = { { RUNFILE_HAVE_MAXDATA, "maxdata" },
			 { RUNFILE_HAVE_RANGE_MIN, "range_min" },
			 { RUNFILE_HAVE_RANGE_MAX, "range_max" } };
	struct daq_channel_info *in = &ch->info;

	for (size_t i = 0; i < AD_ARRAY_SIZE(required); i++)
		if (!(d->have & required[i].bit))
			return ad_error_set(err, AD_ERR_FORMAT,
					    "%s: channel.%s.%s is missing (replay needs it)", t->path,
					    d->name, required[i].key);
	ad_strlcpy(ch->name, d->name, sizeof(ch->name));
	ch->column = table_column(t, d->raw_column);
	in->maxdata = d->maxdata;
	in->range_min = d->range_min;
	in->range_max = d->range_max;
	ad_strlcpy(in->range_unit, d->have & RUNFILE_HAVE_RANGE_UNIT ? d->range_unit : "V",
		   sizeof(in->range_unit));
	ad_strlcpy(in->conv_source, d->have & RUNFILE_HAVE_CONV_SOURCE ? d->conv_source : "linear",
		   sizeof(in->conv_source));
	if (!(d->have & RUNFILE_HAVE_CONVERSION_ORDER)) {
		/* no stored conversion: the range's linear one */
		in->conv.order = 1;
		in->conv.origin = 0;
		in->conv.coef[0] = in->range_min;
		in->conv.coef[1] = (in->range_max - in->range_min) / in->maxdata;
		return 0;
	}
	if (!(d->have & RUNFILE_HAVE_CONVERSION_ORIGIN) ||
	    !(d->have & RUNFILE_HAVE_CONVERSION_COEF))
		return ad_error_set(err, AD_ERR_FORMAT,
				    "%s: channel.%s.%s is missing (replay needs it)", t->path,
				    d->name,
				    d->have & RUNFILE_HAVE_CONVERSION_ORIGIN ? "conversion_coef"
									    : "conversion_origin");
	/* the reader checked that there are conversion_order + 1 coefficients */
	in->conv.order = d->conversion_order;
	in->conv.origin = d->conversion_origin;
	memcpy(in->conv.coef, d->conversion_coef, d->n_conversion_coef * sizeof(double));
	return 0;
}

static void replay_close(void *priv)
{
	struct replay *r = priv;
	if (!r)
		return;
	for (size_t i = 0; i < r->n_file_ch; i++)
		free(r->ch[i].raw);
	free(r->ch);
	free(r->sel);
	free(r);
}

static int replay_open(const char *rest, void **priv, struct ad_error *err)
{
	struct table_read_opts topts = { 0 };
	struct daq_uri_opts o;
	struct ad_table *t = NULL;
	struct replay *r;
	const char *query, *speed;
	const struct runfile_channel *chs[REPLAY_MAX_CHANNELS];
	size_t n;
	int rc;

	r = calloc(1, sizeof(*r));
	if (!r)
		return ad_error_set(err, AD_ERR_NOMEM, "out of memory");
	if ((rc = daq_uri_split(rest, r->path, sizeof(r->path), &query, err)) ||
	    (rc = daq_uri_parse(query, &o, err)) ||
	    (rc = daq_uri_check_known(&o, replay_options, "replay", err)))
		goto fail;
	if (!r->path[0]) {
		rc = ad_error_set(err, AD_ERR_ARG, "replay: no file (replay:PATH[?speed=max|realtime])");
		goto fail;
	}
	speed = daq_uri_opt(&o, "speed");
	r->realtime = 1;
	if (speed && strcmp(speed, "max") == 0)
		r->realtime = 0;
	else if (speed && strcmp(speed, "realtime") != 0) {
		rc = ad_error_set(err, AD_ERR_ARG,
				  "replay: speed: expected max or realtime, got '%s'", speed);
		goto fail;
	}
	topts.select = select_raw;
	if ((rc = table_read(r->path, &topts, &t, err)))
		goto fail;
	/* the reader refused a rate_hz out of its bounds (docs/runfile.md) */
	r->rate_hz = t->rate_hz;
	if (!(r->rate_hz > 0)) {
		rc = ad_error_set(err, AD_ERR_FORMAT,
				  "%s: rate_hz metadata is missing (replay needs the scan rate)",
				  r->path);
		goto fail;
	}
	n = replay_channels(t, chs, REPLAY_MAX_CHANNELS);
	r->ch = calloc(n, sizeof(*r->ch));
	if (!r->ch) {
		rc = ad_error_set(err, AD_ERR_NOMEM, "out of memory");
		goto fail;
	}
	r->n_file_ch = n;
	r->n_rows = t->n_rows;
	for (size_t i = 0; i < n; i++) {
		struct replay_channel *ch = &r->ch[i];
		const double *col;
		if ((rc = load_channel(t, chs[i], ch, err)))
			goto fail;
		col = t->cols[ch->column];
		if (!(ch->raw = malloc(t->n_rows * sizeof(uint32_t)))) {
			rc = ad_error_set(err, AD_ERR_NOMEM, "out of memory");
			goto fail;
		}
		for (size_t k = 0; k < t->n_rows; k++) {
			double v = col[k];
			if (!(v >= 0 && v <= ch->info.maxdata && v == floor(v))) {
				rc = ad_error_set(err, AD_ERR_FORMAT,
						  "%s:%zu: raw count %g in column '%s' is not an integer in 0..%u",
						  r->path, table_row_line(t, k), v,
						  t->col_names[ch->column], (unsigned)ch->info.maxdata);
				goto fail;
			}
			ch->raw[k] = (uint32_t)v;
		}
	}
	{
		const char *b = table_meta(t, "board");
		snprintf(r->board, sizeof(r->board), "replay of %s", b ? b : "a run file");
	}
	table_free(t);
	*priv = r;
	return 0;
fail:
	table_free(t);
	replay_close(r);
	return rc;
}

static const char *replay_board_name(void *priv)
{
	return ((struct replay *)priv)->board;
}

/* The file's channels, in file order, as one analog-input subdevice. */
static int replay_describe(void *priv, cJSON *root, struct ad_error *err)
{
	const struct replay *r = priv;
	cJSON *ai, *chans;

	cJSON_AddStringToObject(root, "board", r->board);
	cJSON_AddStringToObject(root, "path", r->path);
	cJSON_AddNumberToObject(root, "rate_hz", r->rate_hz);
	cJSON_AddNumberToObject(root, "scans", (double)r->n_rows);
	ai = daq_describe_subdevice(root, 0, "ai", (int)r->n_file_ch);
	chans = cJSON_AddArrayToObject(root, "channels");
	if (!ai || !chans)
		return ad_error_set(err, AD_ERR_NOMEM, "out of memory");
	if (r->n_file_ch) {
		/* channels differ in maxdata and range: channel 0's, as comedi lists them */
		const struct daq_channel_info *in = &r->ch[0].info;
		cJSON_AddNumberToObject(ai, "maxdata", in->maxdata);
		cJSON_AddBoolToObject(ai, "maxdata_per_channel", 1);
		daq_describe_range(ai, 0, in->range_min, in->range_max, in->range_unit);
		cJSON_AddBoolToObject(ai, "ranges_per_channel", 1);
	}
	for (size_t i = 0; i < r->n_file_ch; i++)
		cJSON_AddItemToArray(chans, daq_describe_channel((int)i, r->ch[i].name,
								 &r->ch[i].info));
	return 0;
}

static int replay_configure(void *priv, const struct daq_stream_config *cfg,
			    double *actual_rate_hz, struct daq_channel_info *infos,
			    struct ad_error *err)
{
	struct replay *r = priv;
	size_t *sel = calloc(cfg->n_channels, sizeof(size_t));

	if (!sel)
		return ad_error_set(err, AD_ERR_NOMEM, "out of memory");
	for (size_t i = 0; i < cfg->n_channels; i++) {
		const struct daq_channel_req *q = &cfg->channels[i];
		if (q->channel < 0 || (size_t)q->channel >= r->n_file_ch) {
			char list[512] = "";
			size_t len = 0;
			for (size_t k = 0; k < r->n_file_ch && len < sizeof(list) - 80; k++)
				len += (size_t)snprintf(list + len, sizeof(list) - len, "%s%zu = %s",
							k ? ", " : "", k, r->ch[k].name);
			free(sel);
			return ad_error_set(err, AD_ERR_ARG,
					    "replay:%s: channel '%s': no channel %d in the file (it has %zu: %s)",
					    r->path, q->name ? q->name : "?", q->channel,
					    r->n_file_ch, list);
		}
		sel[i] = (size_t)q->channel;
		infos[i] = r->ch[sel[i]].info;
	}
	free(r->sel);
	r->sel = sel;
	r->n_sel = cfg->n_channels;
	r->limit = cfg->n_scans && cfg->n_scans < r->n_rows ? cfg->n_scans : r->n_rows;
	/* The recording's rate is the only one a replay can give. */
	*actual_rate_hz = r->rate_hz;
	return 0;
}

static int replay_start(void *priv, struct ad_error *err)
{
	struct replay *r = priv;
	(void)err;
	r->pos = 0;
	r->t0_s = ad_now_s();
	r->running = 1;
	return 0;
}

static long replay_read(void *priv, uint32_t *buf, size_t max_scans, int timeout_ms,
			struct ad_error *err)
{
	struct replay *r = priv;
	uint64_t avail, n;

	(void)err;
	if (!r->running || r->pos >= r->limit)
		return 0;
	avail = r->limit - r->pos;
	if (r->realtime) {
		/* scans whose time has come by the monotonic clock */
		double now = ad_now_s(), due_s;
		uint64_t due = (uint64_t)((now - r->t0_s) * r->rate_hz);
		if (due <= r->pos) {
			double next = r->t0_s + (double)(r->pos + 1) / r->rate_hz;
			double wait = next - now;
			if (timeout_ms >= 0 && wait > timeout_ms / 1000.0) {
				/* a signal ends this wait: the caller sees its stop
				 * request at once (as the comedi backend's poll) */
				(void)daq_sleep_s(timeout_ms / 1000.0);
				return AD_ERR_AGAIN;
			}
			/*
			 * Nothing is due before next: a signal that ends the
			 * sleep early must not hand out a scan ahead of its time,
			 * so sleep the rest (at most the read's timeout).
			 */
			while (daq_sleep_s(next - ad_now_s()) == AD_ERR_INTERRUPTED)
				;
			now = ad_now_s();
			due = (uint64_t)((now - r->t0_s) * r->rate_hz);
			if (due <= r->pos)
				due = r->pos + 1;
		}
		due_s = (double)(due - r->pos);
		if (due_s < (double)avail)
			avail = due - r->pos;
	}
	n = avail < max_scans ? avail : max_scans;
	for (uint64_t s = 0; s < n; s++)
		for (size_t c = 0; c < r->n_sel; c++)
			buf[s * r->n_sel + c] = r->ch[r->sel[c]].raw[r->pos + s];
	r->pos += n;
	return (long)n;
}

static int replay_stop(void *priv)
{
	((struct replay *)priv)->running = 0;
	return 0;
}

const struct daq_backend_ops daq_replay_ops = {
	.scheme = "replay",
	.open = replay_open,
	.close = replay_close,
	.board_name = replay_board_name,
	.describe = replay_describe,
	.configure = replay_configure,
	.start = replay_start,
	.read = replay_read,
	.stop = replay_stop,
};
