/*
 * sim.c - the `sim:` backend: scheme dispatch to a model (sim:stand,
 * sim:balance), and what all models share (daq/sim.h): options, the
 * deterministic RNG and Gaussian generator, the ADC, the hum phasor,
 * pacing (real time or speed=max) and the overrun of a real card's
 * buffer when the reader falls behind.
 */
#include "daq/sim.h"

#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common/util.h"

/* The models, chosen by the word after "sim:". */
static const struct sim_model *const sim_models[] = {
	&sim_stand_model,
	&sim_balance_model,
};

/* Keys every model accepts (documented in sim.h and docs/sim.md). */
static const char *const sim_common_keys[] = {
	"seed", "speed", "bits", "range_v", "noise_v", "hum_hz", "hum_v",
	"buffer_s", "overrun_at_s", NULL,
};

/* Realtime reads wait until this much data is there (or the timeout). */
#define SIM_MIN_BLOCK_S 0.01

/* ---- RNG ------------------------------------------------------------- */

/* splitmix64 (Vigna), the recommended seeder of xoshiro256**. */
static uint64_t splitmix64(uint64_t *x)
{
	uint64_t z = (*x += 0x9e3779b97f4a7c15ULL);
	z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
	z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
	return z ^ (z >> 31);
}

void sim_rng_seed(struct sim_rng *r, uint64_t seed)
{
	uint64_t x = seed;
	for (int i = 0; i < 4; i++)
		r->s[i] = splitmix64(&x);
}

/* ---- the ziggurat's slow path (tables: daq/sim_ziggurat.c) --------- */

/* Uniform in (0, 1): never 0, so log() is finite. */
static double uniform_open(struct sim_rng *r)
{
	return ((double)(sim_rng_next(r) >> 11) + 0.5) * 0x1.0p-53;
}

/* The ziggurat's rejection branch: the tail (layer 0) or a wedge. */
double sim_gauss_slow(struct sim_rng *r, unsigned layer, int32_t j)
{
	for (;;) {
		double x = j * sim_zig_w[layer];
		if (layer == 0) {
			/* Marsaglia's tail algorithm beyond SIM_ZIG_R. */
			double xt, y;
			do {
				xt = -log(uniform_open(r)) / SIM_ZIG_R;
				y = -log(uniform_open(r));
			} while (y + y < xt * xt);
			return j > 0 ? SIM_ZIG_R + xt : -SIM_ZIG_R - xt;
		}
		if (sim_zig_f[layer] + uniform_open(r) * (sim_zig_f[layer - 1] - sim_zig_f[layer])
		    < exp(-0.5 * x * x))
			return x;
		uint64_t u = sim_rng_next(r);
		layer = (unsigned)(u & (SIM_ZIG_LAYERS - 1));
		j = (int32_t)(u >> 32);
		uint32_t aj = j < 0 ? (uint32_t)(-(int64_t)j) : (uint32_t)j;
		if (aj < sim_zig_k[layer])
			return j * sim_zig_w[layer];
	}
}

/* ---- ADC and phasor -------------------------------------------------- */

void sim_adc_init(struct sim_adc *a, unsigned bits, double range_v)
{
	a->bits = bits;
	a->maxdata = (uint32_t)((1ULL << bits) - 1);
	a->range_v = range_v;
	a->lsb_v = 2.0 * range_v / a->maxdata;
	a->to_raw = a->maxdata / (2.0 * range_v);
	a->offset_raw = range_v * a->to_raw + 0.5;
	a->clipped = 0;
}

void sim_phasor_init(struct sim_phasor *p, double freq_hz, double rate_hz)
{
	double w = 2.0 * AD_PI * freq_hz / rate_hz;
	p->c = 1.0;
	p->s = 0.0;
	p->cr = cos(w);
	p->sr = sin(w);
	p->count = 0;
}

void sim_phasor_renorm(struct sim_phasor *p)
{
	double m = sqrt(p->c * p->c + p->s * p->s);
	p->c /= m;
	p->s /= m;
	p->count = 0;
}

/* ---- option helpers -------------------------------------------------- */

int sim_opt_double(const struct daq_uri_opts *o, const char *model,
		   const char *key, double def, double min, double max,
		   double *out, struct ad_error *err)
{
	const char *v = daq_uri_opt(o, key);
	double x;

	if (!v) {
		*out = def;
		return 0;
	}
	if (ad_parse_double(v, &x) != 0 || x < min || x > max)
		return ad_error_set(err, AD_ERR_ARG,
				    "sim:%s: option '%s': expected a number in [%g, %g], got '%s'",
				    model, key, min, max, v);
	*out = x;
	return 0;
}

int sim_opt_long(const struct daq_uri_opts *o, const char *model,
		 const char *key, long def, long min, long max, long *out,
		 struct ad_error *err)
{
	const char *v = daq_uri_opt(o, key);
	long x;

	if (!v) {
		*out = def;
		return 0;
	}
	if (ad_parse_long(v, &x) != 0 || x < min || x > max)
		return ad_error_set(err, AD_ERR_ARG,
				    "sim:%s: option '%s': expected an integer in [%ld, %ld], got '%s'",
				    model, key, min, max, v);
	*out = x;
	return 0;
}

int sim_opt_choice(const struct daq_uri_opts *o, const char *model,
		   const char *key, const char *const *words, int def,
		   int *out, struct ad_error *err)
{
	const char *v = daq_uri_opt(o, key);
	char list[256] = "";

	if (!v) {
		*out = def;
		return 0;
	}
	for (int i = 0; words[i]; i++) {
		if (strcmp(v, words[i]) == 0) {
			*out = i;
			return 0;
		}
		if (i)
			strncat(list, "|", sizeof(list) - strlen(list) - 1);
		strncat(list, words[i], sizeof(list) - strlen(list) - 1);
	}
	return ad_error_set(err, AD_ERR_ARG, "sim:%s: option '%s': expected %s, got '%s'",
			    model, key, list, v);
}

/* ---- the device ------------------------------------------------------ */

struct sim_dev {
	const struct sim_model *model;
	void *state;
	struct sim_ctx ctx;
	double buffer_s;
	double overrun_at_s;	/* < 0: off */
	/* stream */
	int configured, running;
	size_t n_chan;
	unsigned *chan;
	uint64_t n_scans;	/* 0: continuous */
	uint64_t produced;	/* scans handed out since start */
	uint64_t overrun_scan;	/* UINT64_MAX: none; data up to here was kept */
	double t_start;
};

struct sim_ctx *sim_priv_ctx(void *priv)
{
	return &((struct sim_dev *)priv)->ctx;
}

static void sim_close(void *priv)
{
	struct sim_dev *d = priv;

	if (!d)
		return;
	if (d->state)
		d->model->free(d->state);
	free(d->chan);
	free(d);
}

static int sim_open(const char *rest, void **priv, struct ad_error *err)
{
	struct daq_uri_opts *o = NULL;
	struct sim_dev *d = NULL;
	const char *q = strchr(rest, '?');
	size_t nlen = q ? (size_t)(q - rest) : strlen(rest);
	const struct sim_model *m = NULL;
	const char *allowed[64];
	size_t na = 0;
	long seed, bits;
	int speed, rc;
	char models[128] = "";

	for (size_t i = 0; i < AD_ARRAY_SIZE(sim_models); i++) {
		if (strlen(sim_models[i]->name) == nlen &&
		    strncmp(rest, sim_models[i]->name, nlen) == 0)
			m = sim_models[i];
		if (i)
			strncat(models, ", ", sizeof(models) - strlen(models) - 1);
		strncat(models, "sim:", sizeof(models) - strlen(models) - 1);
		strncat(models, sim_models[i]->name, sizeof(models) - strlen(models) - 1);
	}
	if (!m)
		return ad_error_set(err, AD_ERR_DEVICE,
				    "sim:%.*s: no such simulated device (known: %s)",
				    (int)nlen, rest, models);

	o = calloc(1, sizeof(*o));
	d = calloc(1, sizeof(*d));
	if (!o || !d) {
		rc = ad_error_set(err, AD_ERR_NOMEM, "sim: out of memory");
		goto fail;
	}
	d->model = m;
	rc = daq_uri_parse(q ? q + 1 : "", o, err);
	if (rc)
		goto fail;
	for (size_t i = 0; sim_common_keys[i]; i++)
		allowed[na++] = sim_common_keys[i];
	for (size_t i = 0; m->keys[i] && na + 1 < AD_ARRAY_SIZE(allowed); i++)
		allowed[na++] = m->keys[i];
	allowed[na] = NULL;
	char scheme[48];
	snprintf(scheme, sizeof(scheme), "sim:%s", m->name);
	rc = daq_uri_check_known(o, allowed, scheme, err);
	if (rc)
		goto fail;

	static const char *const speeds[] = { "realtime", "max", NULL };
	double range_v, hum_hz;
	if ((rc = sim_opt_long(o, m->name, "seed", 1, 0, LONG_MAX, &seed, err)) ||
	    (rc = sim_opt_choice(o, m->name, "speed", speeds, 0, &speed, err)) ||
	    (rc = sim_opt_long(o, m->name, "bits", 16, 8, 24, &bits, err)) ||
	    (rc = sim_opt_double(o, m->name, "range_v", 10.0, 1e-3, 1e3, &range_v, err)) ||
	    (rc = sim_opt_double(o, m->name, "noise_v", 0.0, 0.0, 1e3, &d->ctx.noise_v, err)) ||
	    (rc = sim_opt_double(o, m->name, "hum_hz", 50.0, 0.0, 1e4, &hum_hz, err)) ||
	    (rc = sim_opt_double(o, m->name, "hum_v", 0.0, 0.0, 1e3, &d->ctx.hum_v, err)) ||
	    (rc = sim_opt_double(o, m->name, "buffer_s", 4.0, 1e-3, 3600.0, &d->buffer_s, err)) ||
	    (rc = sim_opt_double(o, m->name, "overrun_at_s", -1.0, 0.0, 1e9, &d->overrun_at_s, err)))
		goto fail;
	if (hum_hz != 0.0 && hum_hz != 50.0 && hum_hz != 60.0) {
		rc = ad_error_set(err, AD_ERR_ARG,
				  "sim:%s: option 'hum_hz': expected 50 or 60 (mains) or 0, got '%s'",
				  m->name, daq_uri_opt(o, "hum_hz"));
		goto fail;
	}
	if (!daq_uri_opt(o, "overrun_at_s"))
		d->overrun_at_s = -1.0;
	d->ctx.seed = (uint64_t)seed;
	sim_rng_seed(&d->ctx.rng, d->ctx.seed);
	sim_adc_init(&d->ctx.adc, (unsigned)bits, range_v);
	d->ctx.hum_hz = hum_hz;
	d->ctx.realtime = speed == 0;
	d->ctx.rate_hz = 1000.0;	/* until configured; read_single uses it */
	d->ctx.dt_s = 1e-3;
	sim_phasor_init(&d->ctx.hum, hum_hz, d->ctx.rate_hz);

	rc = m->open(&d->ctx, o, &d->state, err);
	if (rc)
		goto fail;
	free(o);
	*priv = d;
	return 0;
fail:
	free(o);
	sim_close(d);
	return rc;
}

static const char *sim_board_name(void *priv)
{
	return ((struct sim_dev *)priv)->model->board;
}

static unsigned sim_device_caps(void *priv)
{
	const struct sim_dev *d = priv;

	return d->model->caps(d->state);
}

/* What every channel of the simulated card has: the ADC's linear conversion. */
static void sim_channel_info(const struct sim_dev *d, struct daq_channel_info *inf)
{
	memset(inf, 0, sizeof(*inf));
	inf->maxdata = d->ctx.adc.maxdata;
	inf->range_min = -d->ctx.adc.range_v;
	inf->range_max = d->ctx.adc.range_v;
	ad_strlcpy(inf->range_unit, "V", sizeof(inf->range_unit));
	inf->conv.order = 1;
	inf->conv.origin = 0.0;
	inf->conv.coef[0] = -d->ctx.adc.range_v;
	inf->conv.coef[1] = d->ctx.adc.lsb_v;
	ad_strlcpy(inf->conv_source, "linear", sizeof(inf->conv_source));
}

/*
 * The simulated card: analog-input subdevice 0 with the model's named
 * channels and one range, and the model's digital outputs on subdevice
 * SIM_OUTPUT_SUBDEVICE.
 */
static int sim_describe(void *priv, cJSON *root, struct ad_error *err)
{
	const struct sim_dev *d = priv;
	const struct sim_model *m = d->model;
	struct daq_channel_info info;
	cJSON *ai, *chans, *ar;

	sim_channel_info(d, &info);
	cJSON_AddStringToObject(root, "board", m->board);
	cJSON_AddStringToObject(root, "model", m->name);
	ai = daq_describe_subdevice(root, 0, "ai", (int)m->n_channels);
	chans = cJSON_AddArrayToObject(root, "channels");
	if (!ai || !chans)
		return ad_error_set(err, AD_ERR_NOMEM, "sim: out of memory");
	cJSON_AddNumberToObject(ai, "maxdata", info.maxdata);
	daq_describe_range(ai, 0, info.range_min, info.range_max, info.range_unit);
	ar = cJSON_AddArrayToObject(ai, "aref");
	cJSON_AddItemToArray(ar, cJSON_CreateString("ground"));
	for (size_t i = 0; i < m->n_channels; i++)
		cJSON_AddItemToArray(chans, daq_describe_channel((int)i, m->channel_names[i], &info));
	if (m->n_outputs && !daq_describe_subdevice(root, SIM_OUTPUT_SUBDEVICE, "do",
						     (int)m->n_outputs))
		return ad_error_set(err, AD_ERR_NOMEM, "sim: out of memory");
	return 0;
}

/* Channel list of the model for messages: "0 load cell, 1 chamber pressure". */
static void sim_channel_list(const struct sim_model *m, char *buf, size_t size)
{
	buf[0] = 0;
	for (size_t i = 0; i < m->n_channels; i++) {
		size_t l = strlen(buf);
		snprintf(buf + l, size - l, "%s%zu %s", i ? ", " : "", i, m->channel_names[i]);
	}
}

static int sim_check_channel(const struct sim_dev *d, const struct daq_channel_req *r,
			     struct ad_error *err)
{
	const char *name = r->name ? r->name : "?";
	char list[256];

	if (r->subdevice != -1 && r->subdevice != 0)
		return ad_error_set(err, AD_ERR_RANGE,
				    "channel '%s': sim:%s has one analog-input subdevice (0), got subdevice %d",
				    name, d->model->name, r->subdevice);
	if (r->channel < 0 || (size_t)r->channel >= d->model->n_channels) {
		sim_channel_list(d->model, list, sizeof(list));
		return ad_error_set(err, AD_ERR_RANGE,
				    "channel '%s': sim:%s has channels %s; got channel %d",
				    name, d->model->name, list, r->channel);
	}
	if (r->range != 0)
		return ad_error_set(err, AD_ERR_RANGE,
				    "channel '%s': sim:%s has one range (0: +-%g V), got range %d",
				    name, d->model->name, d->ctx.adc.range_v, r->range);
	return 0;
}

/*
 * The simulated card's timer has a 1 ns base: the scan period is rounded
 * to whole nanoseconds, so e.g. 3000 Hz becomes 1e9/333333 Hz, as
 * comedi_command_test adjusts a real card's rate.
 */
static int sim_configure(void *priv, const struct daq_stream_config *cfg,
			 double *actual_rate_hz, struct daq_channel_info *infos,
			 struct ad_error *err)
{
	struct sim_dev *d = priv;
	int rc;

	if (d->running)
		return ad_error_set(err, AD_ERR_ARG, "sim:%s: stream already running",
				    d->model->name);
	if (!(cfg->rate_hz >= 1e-3 && cfg->rate_hz <= 1e8))
		return ad_error_set(err, AD_ERR_RANGE,
				    "sim:%s: rate %g Hz out of the simulated card's range [0.001, 1e8]",
				    d->model->name, cfg->rate_hz);
	if (cfg->n_channels == 0 || !cfg->channels)
		return ad_error_set(err, AD_ERR_ARG, "sim:%s: no channels to scan", d->model->name);
	for (size_t i = 0; i < cfg->n_channels; i++) {
		rc = sim_check_channel(d, &cfg->channels[i], err);
		if (rc)
			return rc;
	}
	unsigned *chan = malloc(cfg->n_channels * sizeof(*chan));
	if (!chan)
		return ad_error_set(err, AD_ERR_NOMEM, "sim: out of memory");
	free(d->chan);
	d->chan = chan;
	d->n_chan = cfg->n_channels;
	for (size_t i = 0; i < cfg->n_channels; i++)
		d->chan[i] = (unsigned)cfg->channels[i].channel;

	double period_ns = round(1e9 / cfg->rate_hz);
	d->ctx.rate_hz = 1e9 / period_ns;
	d->ctx.dt_s = period_ns * 1e-9;
	d->n_scans = cfg->n_scans;
	if (cfg->buffer_bytes) {
		double bs = (double)cfg->buffer_bytes /
			    (sizeof(uint32_t) * d->n_chan * d->ctx.rate_hz);
		if (bs > 0.0)
			d->buffer_s = bs;
	}
	/* every stream starts from the seed: determinism by seed */
	sim_rng_seed(&d->ctx.rng, d->ctx.seed);
	sim_phasor_init(&d->ctx.hum, d->ctx.hum_hz, d->ctx.rate_hz);
	d->ctx.adc.clipped = 0;
	rc = d->model->configure(d->state, err);
	if (rc)
		return rc;
	for (size_t i = 0; i < cfg->n_channels; i++)
		sim_channel_info(d, &infos[i]);
	*actual_rate_hz = d->ctx.rate_hz;
	d->configured = 1;
	return 0;
}

static int sim_start(void *priv, struct ad_error *err)
{
	struct sim_dev *d = priv;

	if (!d->configured)
		return ad_error_set(err, AD_ERR_ARG, "sim:%s: start before configure",
				    d->model->name);
	d->produced = 0;
	d->overrun_scan = UINT64_MAX;
	d->t_start = ad_now_s();
	d->running = 1;
	return 0;
}

static int sim_overrun(const struct sim_dev *d, struct ad_error *err)
{
	return ad_error_set(err, AD_ERR_OVERRUN,
			    "sim:%s: buffer overrun after %llu scans (%.3f s): the reader fell more than %g s behind",
			    d->model->name, (unsigned long long)d->produced,
			    (double)d->produced * d->ctx.dt_s, d->buffer_s);
}

static long sim_read(void *priv, uint32_t *buf, size_t max_scans, int timeout_ms,
		     struct ad_error *err)
{
	struct sim_dev *d = priv;
	uint64_t n = max_scans;

	if (!d->running)
		return ad_error_set(err, AD_ERR_ARG, "sim:%s: read without a running stream",
				    d->model->name);
	if (d->n_scans && d->produced >= d->n_scans)
		return 0;
	if (d->produced >= d->overrun_scan)
		return sim_overrun(d, err);
	if (d->overrun_at_s >= 0.0) {
		uint64_t at = (uint64_t)ceil(d->overrun_at_s * d->ctx.rate_hz);
		if (d->produced >= at)
			return ad_error_set(err, AD_ERR_OVERRUN,
					    "sim:%s: buffer overrun at %.3f s (overrun_at_s)",
					    d->model->name, (double)d->produced * d->ctx.dt_s);
		if (n > at - d->produced)
			n = at - d->produced;
	}
	if (d->n_scans && n > d->n_scans - d->produced)
		n = d->n_scans - d->produced;

	if (d->ctx.realtime) {
		double deadline = timeout_ms < 0 ? INFINITY : ad_now_s() + timeout_ms * 1e-3;
		uint64_t want = (uint64_t)ceil(SIM_MIN_BLOCK_S * d->ctx.rate_hz);
		if (want > n)
			want = n;
		if (want < 1)
			want = 1;
		for (;;) {
			double now = ad_now_s();
			uint64_t due = (uint64_t)((now - d->t_start) * d->ctx.rate_hz);
			uint64_t avail = due > d->produced ? due - d->produced : 0;
			double cap = d->buffer_s * d->ctx.rate_hz;
			if ((double)avail > cap && d->overrun_scan == UINT64_MAX)
				/* the card's buffer filled up: what it held is kept */
				d->overrun_scan = d->produced + (uint64_t)cap;
			if (d->overrun_scan != UINT64_MAX && avail > d->overrun_scan - d->produced)
				avail = d->overrun_scan - d->produced;
			if (d->produced >= d->overrun_scan)
				return sim_overrun(d, err);
			if (avail >= want || (avail > 0 && now >= deadline)) {
				if (n > avail)
					n = avail;
				break;
			}
			if (now >= deadline)
				return AD_ERR_AGAIN;
			double wait = (double)(d->produced + want) * d->ctx.dt_s - (now - d->t_start);
			if (wait > deadline - now)
				wait = deadline - now;
			/*
			 * A signal ends the wait early and the loop asks the
			 * clock again what is due, so pacing holds; the caller
			 * sees its stop request when this block (at most
			 * SIM_MIN_BLOCK_S) has come.
			 */
			(void)daq_sleep_s(wait);
		}
	}
	if (n == 0)
		return AD_ERR_AGAIN;
	d->model->generate(d->state, (size_t)n, d->chan, d->n_chan, buf);
	d->produced += n;
	return (long)n;
}

static int sim_stop(void *priv)
{
	((struct sim_dev *)priv)->running = 0;
	return 0;
}

static int sim_unsupported(const struct sim_dev *d, const char *what, struct ad_error *err)
{
	return ad_error_set(err, AD_ERR_UNSUPPORTED, "sim:%s: %s is not simulated",
			    d->model->name, what);
}

static int sim_fire(void *priv, uint64_t *scan, struct ad_error *err)
{
	struct sim_dev *d = priv;
	int rc;

	if (!d->model->fire)
		return sim_unsupported(d, "the fire command", err);
	rc = d->model->fire(d->state, d->produced, err);
	if (rc == 0 && scan)
		*scan = d->produced;
	return rc;
}

static int sim_output_configure(void *priv, const struct daq_output_req *req,
				struct ad_error *err)
{
	struct sim_dev *d = priv;

	if (!d->model->output_configure)
		return sim_unsupported(d, "an output", err);
	return d->model->output_configure(d->state, req, err);
}

static int sim_output_set(void *priv, int on, struct ad_error *err)
{
	struct sim_dev *d = priv;

	if (!d->model->output_set)
		return sim_unsupported(d, "an output", err);
	return d->model->output_set(d->state, on, d->produced, err);
}

static int sim_read_single(void *priv, const struct daq_channel_req *ch, double *value,
			   struct ad_error *err)
{
	struct sim_dev *d = priv;
	int rc;

	if (!d->model->read_single)
		return sim_unsupported(d, "a single reading", err);
	rc = sim_check_channel(d, ch, err);
	if (rc)
		return rc;
	return d->model->read_single(d->state, (unsigned)ch->channel, value, err);
}

static int sim_set_load_kg(void *priv, double kg, struct ad_error *err)
{
	struct sim_dev *d = priv;

	if (!d->model->set_load_kg)
		return sim_unsupported(d, "a static load", err);
	return d->model->set_load_kg(d->state, kg, err);
}

const struct daq_backend_ops daq_sim_ops = {
	.scheme = "sim",
	.caps = DAQ_CAP_SIMULATED,
	.device_caps = sim_device_caps,
	.open = sim_open,
	.close = sim_close,
	.board_name = sim_board_name,
	.describe = sim_describe,
	.configure = sim_configure,
	.start = sim_start,
	.read = sim_read,
	.stop = sim_stop,
	.fire = sim_fire,
	.output_configure = sim_output_configure,
	.output_set = sim_output_set,
	.read_single = sim_read_single,
	.sim_set_load_kg = sim_set_load_kg,
};
