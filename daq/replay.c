/*
 * replay.c - the replay backend, `replay:PATH[?speed=max|realtime]`: plays
 * a run file back through the device interface (libsigrok's
 * virtual-session habit), so that acquisition code and tests can run on
 * recorded data. Raw counts come from the channels' raw columns, the rate
 * from rate_hz, and each channel's maxdata, range and conversion from the
 * metadata runfile_meta_channel() wrote. Scan order: the stream config's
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

/* Channel names, in file order, from the "channel.NAME.raw_column" keys. */
static int list_channels(const struct ad_table *t, char names[][64], size_t max,
			 size_t *n)
{
	*n = 0;
	for (size_t i = 0; i < t->n_meta; i++) {
		const char *k = t->meta_keys[i], *dot;
		size_t len;
		if (strncmp(k, "channel.", 8) != 0)
			continue;
		dot = strrchr(k, '.');
		if (!dot || strcmp(dot, ".raw_column") != 0)
			continue;
		len = (size_t)(dot - (k + 8));
		if (len == 0 || len >= 64 || *n == max)
			continue;
		memcpy(names[*n], k + 8, len);
		names[*n][len] = '\0';
		(*n)++;
	}
	return 0;
}

static const char *chan_meta(const struct ad_table *t, const char *name, const char *key)
{
	char k[160];
	snprintf(k, sizeof(k), "channel.%s.%s", name, key);
	return table_meta(t, k);
}

static int select_raw(const struct ad_table *t, unsigned char *want, void *user,
		      struct ad_error *err)
{
	char names[REPLAY_MAX_CHANNELS][64];
	size_t n;
	(void)user;

	if (!t->is_runfile)
		return ad_error_set(err, AD_ERR_FORMAT,
				    "%s: not an aerodaq run file (replay needs one; its first line is '# aerodaq-run: 1')",
				    t->path);
	list_channels(t, names, REPLAY_MAX_CHANNELS, &n);
	if (n == 0)
		return ad_error_set(err, AD_ERR_FORMAT,
				    "%s: the run file has no raw-count columns (no channel.NAME.raw_column metadata); it cannot be replayed",
				    t->path);
	for (size_t i = 0; i < n; i++) {
		const char *col = chan_meta(t, names[i], "raw_column");
		int c = table_column(t, col);
		if (c < 0)
			return ad_error_set(err, AD_ERR_FORMAT,
					    "%s: channel.%s.raw_column names '%s', which is not a column of the file",
					    t->path, names[i], col);
		want[c] = 1;
	}
	return 0;
}

static int meta_double(const struct ad_table *t, const char *name, const char *key,
		       double *out, int required, struct ad_error *err)
{
	const char *v = chan_meta(t, name, key);
	if (!v) {
		if (!required)
			return 1;
		return ad_error_set(err, AD_ERR_FORMAT,
				    "%s: channel.%s.%s is missing (replay needs it)", t->path,
				    name, key);
	}
	if (ad_parse_double(v, out) != 0)
		return ad_error_set(err, AD_ERR_FORMAT,
				    "%s: channel.%s.%s: expected a number, got '%s'", t->path,
				    name, key, v);
	return 0;
}

static int load_channel(const struct ad_table *t, const char *name,
			struct replay_channel *ch, struct ad_error *err)
{
	struct daq_channel_info *in = &ch->info;
	double maxdata, order = 1, v;
	const char *s;
	int rc;

	ad_strlcpy(ch->name, name, sizeof(ch->name));
	ch->column = table_column(t, chan_meta(t, name, "raw_column"));
	if ((rc = meta_double(t, name, "maxdata", &maxdata, 1, err)))
		return rc;
	if (maxdata < 1 || maxdata > 4294967295.0 || maxdata != floor(maxdata))
		return ad_error_set(err, AD_ERR_FORMAT,
				    "%s: channel.%s.maxdata: expected an integer 1..4294967295, got %g",
				    t->path, name, maxdata);
	in->maxdata = (uint32_t)maxdata;
	if ((rc = meta_double(t, name, "range_min", &in->range_min, 1, err)) ||
	    (rc = meta_double(t, name, "range_max", &in->range_max, 1, err)))
		return rc;
	s = chan_meta(t, name, "range_unit");
	ad_strlcpy(in->range_unit, s ? s : "V", sizeof(in->range_unit));
	s = chan_meta(t, name, "conv_source");
	ad_strlcpy(in->conv_source, s ? s : "linear", sizeof(in->conv_source));

	rc = meta_double(t, name, "conversion_order", &order, 0, err);
	if (rc < 0)
		return rc;
	if (rc == 1) {
		/* no stored conversion: the range's linear one */
		in->conv.order = 1;
		in->conv.origin = 0;
		in->conv.coef[0] = in->range_min;
		in->conv.coef[1] = (in->range_max - in->range_min) / maxdata;
		return 0;
	}
	if (order < 0 || order > 3 || order != floor(order))
		return ad_error_set(err, AD_ERR_FORMAT,
				    "%s: channel.%s.conversion_order: expected 0..3, got %g",
				    t->path, name, order);
	in->conv.order = (unsigned)order;
	if ((rc = meta_double(t, name, "conversion_origin", &in->conv.origin, 1, err)))
		return rc;
	s = chan_meta(t, name, "conversion_coef");
	if (!s)
		return ad_error_set(err, AD_ERR_FORMAT,
				    "%s: channel.%s.conversion_coef is missing (replay needs it)",
				    t->path, name);
	{
		char buf[512], *save = NULL, *tok;
		unsigned n = 0;
		ad_strlcpy(buf, s, sizeof(buf));
		for (tok = strtok_r(buf, " \t", &save); tok; tok = strtok_r(NULL, " \t", &save)) {
			if (n > in->conv.order || ad_parse_double(tok, &v) != 0)
				return ad_error_set(err, AD_ERR_FORMAT,
						    "%s: channel.%s.conversion_coef: expected %u numbers, got '%s'",
						    t->path, name, in->conv.order + 1, s);
			in->conv.coef[n++] = v;
		}
		if (n != in->conv.order + 1)
			return ad_error_set(err, AD_ERR_FORMAT,
					    "%s: channel.%s.conversion_coef: expected %u numbers, got '%s'",
					    t->path, name, in->conv.order + 1, s);
	}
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
	const char *query, *speed, *rate;
	char names[REPLAY_MAX_CHANNELS][64];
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
	rate = table_meta(t, "rate_hz");
	if (!rate || ad_parse_double(rate, &r->rate_hz) != 0 || !(r->rate_hz > 0)) {
		rc = ad_error_set(err, AD_ERR_FORMAT,
				  "%s: rate_hz metadata %s (replay needs the scan rate)",
				  r->path, rate ? "is not a positive number" : "is missing");
		goto fail;
	}
	list_channels(t, names, REPLAY_MAX_CHANNELS, &n);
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
		if ((rc = load_channel(t, names[i], ch, err)))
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
